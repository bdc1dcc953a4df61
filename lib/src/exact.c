/* The exact solution of a small remaining problem (exact.h).
 *
 * A depth-first walk over every allowed sequence, iterative (its depth is
 * bounded by RC_EXACT_MAX_DEPTH and its stack is carved at create). Depth d
 * holds the states at the start of step d of the remaining mission, the
 * particles short on some step before it and the return so far. A child at
 * depth d + 1 recomputes a group only when the group's states at depth d or
 * its subset differ from those that produced the states depth d + 1 holds
 * now: each group's states carry a version (a number that changes whenever
 * they are recomputed), and what a depth's group was computed from (its
 * parent's version and the subset) is kept. Siblings that differ only in
 * other groups, and cousins whose parents share the group's states, reuse
 * them; the result is bit for bit that of stepping again.
 *
 * Branch and bound: losses and change penalties are never negative, so a
 * prefix's return is an upper bound on every completion's; and a particle
 * lost stays lost, so each later step loses at least the objective's weight
 * on the lost share times the share lost so far. A prefix whose bound does
 * not beat the best sequence (or, with explain, the best sequence of its
 * first configuration) is not descended. */
#include "exact.h"

#include "reconf/clock.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#define ALIGN 64

/* What a depth's states of one group were computed from. */
typedef struct {
  uint64_t parent_version; /* the version of the group's states one depth up */
  unsigned subset;         /* the group's subset in the step between them */
} origin_t;

struct rc_exact {
  rc_model_t model;
  size_t n, groups, configurations, state_dim;
  size_t first_dim[RC_MAX_GROUPS], dims[RC_MAX_GROUPS];
  rc_particles_t base;                        /* the root's copy: depth 0, and the parameters
                                                 and weights every depth reads */
  rc_particles_t view[RC_EXACT_MAX_DEPTH + 1]; /* states per depth; base's parameters */
  uint64_t version[RC_EXACT_MAX_DEPTH + 1][RC_MAX_GROUPS];
  origin_t origin[RC_EXACT_MAX_DEPTH + 1][RC_MAX_GROUPS];
  unsigned char *flags[RC_EXACT_MAX_DEPTH + 1][RC_MAX_GROUPS]; /* short in the group, the
                                                                  step into that depth */
  unsigned char *ever[RC_EXACT_MAX_DEPTH + 1]; /* short on a step before that depth */
  uint16_t *lists;                             /* per depth: what the history admits */
  double total_weight;                         /* the root's, per solve */
};

/* The walk's position: per depth the configurations to try, the next one,
 * the one taken, the return and history before it. */
typedef struct {
  const uint16_t *list[RC_EXACT_MAX_DEPTH];
  size_t count[RC_EXACT_MAX_DEPTH], next[RC_EXACT_MAX_DEPTH];
  uint16_t act[RC_EXACT_MAX_DEPTH];
  double ret[RC_EXACT_MAX_DEPTH + 1];
  rc_history_t hist[RC_EXACT_MAX_DEPTH + 1];
  uint64_t versions; /* the last version handed out */
} walk_t;

static size_t align_up(size_t x) { return (x + ALIGN - 1) / ALIGN * ALIGN; }

/* The solver's arrays after its struct, in one block: the root's copy,
 * then each depth's states, then each depth's `ever` and group flags, then
 * the lists. Every piece is a multiple of ALIGN, so each starts aligned. */
static size_t block_bytes(const rc_model_t *m) {
  const size_t n = m->particles, groups = m->ops->groups(m->self);
  const size_t configurations = m->ops->configurations(m->self);
  return rc_particles_bytes_dims(m->state_dim, m->param_dim, n) +
         RC_EXACT_MAX_DEPTH * m->state_dim * align_up(n * sizeof(double)) +
         (RC_EXACT_MAX_DEPTH + 1) * (groups + 1) * align_up(n) +
         align_up(RC_EXACT_MAX_DEPTH * configurations * sizeof(uint16_t));
}

size_t rc_exact_bytes(const rc_model_t *m) {
  return align_up(sizeof(rc_exact_t)) + block_bytes(m) + 2 * ALIGN;
}

/* The next `bytes` of the block. */
static void *take(unsigned char **cursor, size_t bytes) {
  void *piece = *cursor;
  *cursor += bytes;
  return piece;
}

rc_exact_t *rc_exact_create(const rc_model_t *m, rc_arena_t *arena) {
  if (rc_arena_remaining(arena, ALIGN) < rc_exact_bytes(m)) {
    return NULL;
  }
  rc_exact_t *ex = rc_arena_alloc(arena, sizeof *ex, ALIGN);
  unsigned char *cursor = rc_arena_alloc(arena, block_bytes(m), ALIGN);
  memset(ex, 0, sizeof *ex); /* both fit: the size was checked */
  ex->model = *m;
  ex->n = m->particles;
  ex->groups = m->ops->groups(m->self);
  ex->configurations = m->ops->configurations(m->self);
  ex->state_dim = m->state_dim;
  for (size_t g = 0; g < ex->groups; g++) {
    ex->dims[g] = m->ops->group_states(m->self, g, &ex->first_dim[g]);
  }
  const size_t set = rc_particles_bytes_dims(m->state_dim, m->param_dim, ex->n);
  /* Cannot fail: the piece has the bytes the same function asks for. */
  (void)rc_particles_init_dims(&ex->base, m->state_dim, m->param_dim, ex->n, take(&cursor, set),
                               set);
  for (size_t d = 1; d <= RC_EXACT_MAX_DEPTH; d++) {
    ex->view[d] = ex->base; /* the parameters and weights are base's; the states are own */
    for (size_t k = 0; k < m->state_dim; k++) {
      ex->view[d].state[k] = take(&cursor, align_up(ex->n * sizeof(double)));
    }
  }
  for (size_t d = 0; d <= RC_EXACT_MAX_DEPTH; d++) {
    ex->ever[d] = take(&cursor, align_up(ex->n));
    for (size_t g = 0; g < ex->groups; g++) {
      ex->flags[d][g] = take(&cursor, align_up(ex->n));
    }
  }
  ex->lists = take(&cursor, align_up(RC_EXACT_MAX_DEPTH * ex->configurations * sizeof(uint16_t)));
  return ex;
}

/* a * b, saturated at UINT64_MAX. */
static uint64_t times(uint64_t a, uint64_t b) {
  return b != 0 && a > UINT64_MAX / b ? UINT64_MAX : a * b;
}

uint64_t rc_exact_sequences(const rc_improve_problem_t *prob) {
  uint64_t count = 1;
  for (size_t d = 0; d < prob->horizon; d++) {
    count = times(count, prob->allowed_count[d]);
  }
  return count;
}

/* Depth d's configurations: the problem's, filtered by the history when
 * there are constraints. */
static void fill_list(rc_exact_t *ex, const rc_improve_problem_t *prob, walk_t *w, size_t d) {
  w->next[d] = 0;
  if (prob->constraints == NULL) {
    w->list[d] = prob->allowed[d];
    w->count[d] = prob->allowed_count[d];
    return;
  }
  uint16_t *out = ex->lists + d * ex->configurations;
  w->count[d] = rc_constraints_filter(prob->constraints, &w->hist[d], prob->allowed[d],
                                      prob->allowed_count[d], out);
  w->list[d] = out;
}

/* The whole tree's nodes below the root, without the constraints. */
static uint64_t tree_nodes(const rc_improve_problem_t *prob) {
  uint64_t level = 1, nodes = 0;
  for (size_t d = 0; d < prob->horizon; d++) {
    level = times(level, prob->allowed_count[d]);
    nodes = nodes > UINT64_MAX - level ? UINT64_MAX : nodes + level;
  }
  return nodes;
}

/* With constraints, whether the sequences the rules admit are at most
 * `max_sequences` and their tree's nodes at most `max_nodes` (0: any): a
 * depth-first count over the histories, as the walk filters them, that
 * stops as soon as a cap is passed. Every prefix has a continuation (the
 * filter gives every configuration when the rules admit none), so it
 * visits at most horizon times max_sequences prefixes. Where the rules have
 * used up the switches, a long remainder can leave a single sequence. */
static int admitted_within(rc_exact_t *ex, const rc_improve_problem_t *prob,
                           uint64_t max_sequences, uint64_t max_nodes) {
  walk_t w;
  w.hist[0] = *prob->history;
  fill_list(ex, prob, &w, 0);
  uint64_t sequences = 0, nodes = 0;
  const size_t last = prob->horizon - 1;
  for (size_t d = 0;;) {
    if (d == last) { /* the leaves, counted at once */
      sequences += w.count[d];
      nodes += w.count[d];
      if (sequences > max_sequences || (max_nodes != 0 && nodes > max_nodes)) {
        return 0;
      }
      w.next[d] = w.count[d];
    }
    if (w.next[d] == w.count[d]) {
      if (d == 0) {
        return 1;
      }
      d--;
      continue;
    }
    const uint16_t c = w.list[d][w.next[d]++];
    if (max_nodes != 0 && ++nodes > max_nodes) {
      return 0;
    }
    d++;
    w.hist[d] = w.hist[d - 1];
    rc_history_push(prob->constraints, &w.hist[d], c);
    fill_list(ex, prob, &w, d);
  }
}

int rc_exact_applies(rc_exact_t *ex, const rc_improve_problem_t *prob, uint64_t max_sequences,
                     uint64_t max_nodes) {
  if (prob->horizon == 0 || prob->horizon > RC_EXACT_MAX_DEPTH) {
    return 0;
  }
  if (rc_exact_sequences(prob) <= max_sequences &&
      (max_nodes == 0 || tree_nodes(prob) <= max_nodes)) {
    return 1;
  }
  /* Over the bound without the rules: the rules may still admit few. */
  return ex != NULL && prob->constraints != NULL &&
         admitted_within(ex, prob, max_sequences, max_nodes);
}

static int must_stop(const rc_improve_problem_t *prob) {
  if (prob->cancel != NULL && atomic_load(prob->cancel) != 0) {
    return 1;
  }
  return prob->deadline_s > 0.0 && rc_clock_now_s(prob->clock) >= prob->deadline_s;
}

/* Depth d + 1's states and flags of group g under c: recomputed unless they
 * already come from the same parent states and subset. */
static rc_status_t child_group(rc_exact_t *ex, const rc_improve_problem_t *prob, walk_t *w,
                               size_t d, size_t g, uint16_t c, rc_exact_stats_t *stats) {
  const rc_model_t *m = &ex->model;
  const origin_t want = {ex->version[d][g], m->ops->group_subset(m->self, c, g)};
  origin_t *have = &ex->origin[d + 1][g];
  if (have->parent_version == want.parent_version && have->subset == want.subset) {
    stats->reused_groups++;
    return RC_OK;
  }
  rc_particles_t *to = &ex->view[d + 1];
  for (size_t k = ex->first_dim[g]; k < ex->first_dim[g] + ex->dims[g]; k++) {
    memcpy(to->state[k], ex->view[d].state[k], ex->n * sizeof(double));
  }
  /* Marked invalid first: a failed step leaves states no origin describes. */
  *have = (origin_t){0, 0};
  rc_status_t st = m->ops->step_group(m->self, to, g, c, prob->mission, prob->step0 + d);
  if (st != RC_OK) {
    return st;
  }
  memset(ex->flags[d + 1][g], 0, ex->n);
  m->ops->mark_short(m->self, to, c, prob->mission, prob->step0 + d, 1u << g,
                     ex->flags[d + 1][g]);
  *have = want;
  ex->version[d + 1][g] = ++w->versions;
  stats->group_steps++;
  stats->particle_steps += ex->n;
  return RC_OK;
}

/* The step's loss under c from depth d + 1's flags, and depth d + 1's
 * `ever`; *lost_share is the weight short on this step or before. */
static double step_loss(rc_exact_t *ex, const rc_improve_problem_t *prob, size_t d,
                        double *lost_share) {
  const double *weight = ex->base.weight;
  const unsigned char *before = ex->ever[d];
  unsigned char *after = ex->ever[d + 1];
  double risk = 0.0, first = 0.0, lost = 0.0;
  for (size_t i = 0; i < ex->n; i++) {
    unsigned char is_short = 0;
    for (size_t g = 0; g < ex->groups; g++) {
      is_short |= ex->flags[d + 1][g][i];
    }
    is_short = is_short != 0;
    after[i] = (unsigned char)(before[i] | is_short);
    risk += is_short ? weight[i] : 0.0;
    first += is_short && !before[i] ? weight[i] : 0.0;
    lost += after[i] ? weight[i] : 0.0;
  }
  const double total = ex->total_weight; /* positive: the planner checks the root's weights */
  *lost_share = lost / total;
  return rc_objective_step_loss(&prob->loss, risk / total, first / total, lost / total);
}

/* What the walk keeps: the best sequence overall and, with explain, the
 * best of each first configuration. */
typedef struct {
  uint16_t *actions;
  double *ret;
  rc_explain_t *explain;
  double *first_best; /* per configuration, with explain */
} best_t;

static double bound_to_beat(const best_t *b, const walk_t *w) {
  return b->explain != NULL ? b->first_best[w->act[0]] : *b->ret;
}

static void offer_leaf(const rc_improve_problem_t *prob, best_t *b, const walk_t *w, double r) {
  if (b->explain != NULL && r > b->first_best[w->act[0]]) {
    b->first_best[w->act[0]] = r;
    rc_explain_record(b->explain, w->act, r, 1);
  }
  if (r > *b->ret) {
    *b->ret = r;
    memcpy(b->actions, w->act, prob->horizon * sizeof *w->act);
  }
}

/* Evaluate the next configuration c of depth d; *descend is set when its
 * subtree may hold a better sequence. */
static rc_status_t try_child(rc_exact_t *ex, const rc_improve_problem_t *prob, walk_t *w,
                             best_t *b, size_t d, uint16_t c, int *descend,
                             rc_exact_stats_t *stats) {
  *descend = 0;
  for (size_t g = 0; g < ex->groups; g++) {
    rc_status_t st = child_group(ex, prob, w, d, g, c, stats);
    if (st != RC_OK) {
      return st;
    }
  }
  stats->nodes++;
  double lost_share;
  const double loss = step_loss(ex, prob, d, &lost_share);
  const int last = d == 0 ? prob->previous : w->act[d - 1];
  const double penalty = last >= 0 && c != last ? prob->change_penalty : 0.0;
  w->act[d] = c;
  w->ret[d + 1] = w->ret[d] - loss - penalty;
  const size_t left = prob->horizon - d - 1;
  if (left == 0) {
    stats->leaves++;
    offer_leaf(prob, b, w, w->ret[d + 1]);
    return RC_OK;
  }
  const double bound = w->ret[d + 1] - prob->loss.lost * lost_share * (double)left;
  if (!(bound > bound_to_beat(b, w))) {
    stats->pruned++;
    return RC_OK;
  }
  *descend = 1;
  return RC_OK;
}

/* Start a solve: depth 0 is the root, nothing at the depths below is
 * valid, no particle is short yet. */
static rc_status_t start(rc_exact_t *ex, const rc_improve_problem_t *prob, walk_t *w) {
  rc_status_t st = rc_particles_copy(&ex->base, prob->root);
  if (st != RC_OK) {
    return st;
  }
  ex->view[0] = ex->base;
  for (size_t d = 1; d <= prob->horizon; d++) {
    ex->view[d].count = ex->base.count;
  }
  memset(ex->version, 0, sizeof ex->version);
  memset(ex->origin, 0, sizeof ex->origin);
  memset(ex->ever[0], 0, ex->n);
  ex->total_weight = 0.0;
  for (size_t i = 0; i < ex->n; i++) {
    ex->total_weight += ex->base.weight[i];
  }
  w->versions = 0;
  for (size_t g = 0; g < ex->groups; g++) {
    ex->version[0][g] = ++w->versions; /* versions start at 1: origin 0 matches nothing */
  }
  w->ret[0] = 0.0;
  if (prob->constraints != NULL) {
    w->hist[0] = *prob->history;
  }
  return RC_OK;
}

rc_status_t rc_exact_solve(rc_exact_t *ex, const rc_improve_problem_t *prob,
                           rc_explain_t *explain, uint16_t *actions, double *ret,
                           rc_exact_stats_t *stats) {
  assert(ex != NULL && prob != NULL && actions != NULL && ret != NULL && stats != NULL);
  memset(stats, 0, sizeof *stats);
  if (prob->horizon == 0 || prob->horizon > RC_EXACT_MAX_DEPTH) {
    return RC_E_INVALID_ARG;
  }
  double first_best[RC_MAX_CONFIGURATIONS];
  for (size_t c = 0; c < ex->configurations; c++) {
    first_best[c] = -INFINITY;
  }
  if (explain != NULL && isfinite(*ret)) {
    first_best[actions[0]] = *ret; /* the incumbent stands for its first configuration */
  }
  best_t best = {actions, ret, explain, first_best};
  walk_t w;
  rc_status_t st = start(ex, prob, &w);
  size_t d = 0;
  if (st == RC_OK) {
    fill_list(ex, prob, &w, 0);
  }
  while (st == RC_OK) {
    if (w.next[d] == w.count[d]) { /* depth d is done */
      if (d == 0) {
        stats->complete = 1;
        break;
      }
      d--;
      continue;
    }
    if (must_stop(prob)) {
      break;
    }
    const uint16_t c = w.list[d][w.next[d]++];
    int descend;
    st = try_child(ex, prob, &w, &best, d, c, &descend, stats);
    if (st == RC_OK && descend) {
      d++;
      if (prob->constraints != NULL) {
        w.hist[d] = w.hist[d - 1];
        rc_history_push(prob->constraints, &w.hist[d], c);
      }
      fill_list(ex, prob, &w, d);
    }
  }
  return st;
}
