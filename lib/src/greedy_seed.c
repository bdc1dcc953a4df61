/* The greedy first incumbent of the planner (greedy_seed.h). */
#include "greedy_seed.h"

#include "reconf/clock.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#define ALIGN 64
#define TIE 1e-12

struct rc_greedy_seed {
  rc_model_t model;
  size_t n, groups;
  size_t first_dim[RC_MAX_GROUPS], dims[RC_MAX_GROUPS];
  unsigned radix[RC_MAX_GROUPS];
  size_t offset[RC_MAX_GROUPS]; /* first (group, subset) row of each group */
  size_t rows;                  /* sum over groups of radix */
  rc_particles_t cur, tmp;
  unsigned char *flags; /* rows x n: short under that group subset */
  unsigned char *ever;  /* n: short on some step so far */
  double *wear;         /* rows */
  int *rep;             /* rows: an allowed configuration giving that subset, or -1 */
};

static size_t align_up(size_t x) { return (x + ALIGN - 1) / ALIGN * ALIGN; }

static int past_deadline(const rc_improve_problem_t *prob) {
  return prob->deadline_s > 0.0 && rc_clock_now_s(prob->clock) >= prob->deadline_s;
}

static size_t rows_of(const rc_model_t *m) {
  size_t rows = 0;
  for (size_t g = 0; g < m->ops->groups(m->self); g++) {
    rows += m->ops->group_radix(m->self, g);
  }
  return rows;
}

size_t rc_greedy_seed_bytes(const rc_model_t *m) {
  const size_t n = m->particles, rows = rows_of(m);
  return align_up(sizeof(rc_greedy_seed_t)) +
         2 * rc_particles_bytes_dims(m->state_dim, m->param_dim, n) + align_up(rows * n) +
         align_up(n) + align_up(rows * sizeof(double)) + align_up(rows * sizeof(int)) + 8 * ALIGN;
}

static int carve_set(rc_arena_t *arena, const rc_model_t *m, rc_particles_t *set) {
  const size_t bytes = rc_particles_bytes_dims(m->state_dim, m->param_dim, m->particles);
  void *mem = rc_arena_alloc(arena, bytes, ALIGN);
  return mem && rc_particles_init_dims(set, m->state_dim, m->param_dim, m->particles, mem,
                                       bytes) == RC_OK;
}

rc_greedy_seed_t *rc_greedy_seed_create(const rc_model_t *m, rc_arena_t *arena) {
  if (rc_arena_remaining(arena, ALIGN) < rc_greedy_seed_bytes(m)) {
    return NULL;
  }
  rc_greedy_seed_t *gs = rc_arena_alloc(arena, sizeof *gs, ALIGN);
  memset(gs, 0, sizeof *gs);
  gs->model = *m;
  gs->n = m->particles;
  gs->groups = m->ops->groups(m->self);
  for (size_t g = 0; g < gs->groups; g++) {
    gs->dims[g] = m->ops->group_states(m->self, g, &gs->first_dim[g]);
    gs->radix[g] = m->ops->group_radix(m->self, g);
    gs->offset[g] = gs->rows;
    gs->rows += gs->radix[g];
  }
  int ok = carve_set(arena, m, &gs->cur) && carve_set(arena, m, &gs->tmp);
  gs->flags = rc_arena_alloc(arena, gs->rows * gs->n, ALIGN);
  gs->ever = rc_arena_alloc(arena, gs->n, ALIGN);
  gs->wear = rc_arena_alloc(arena, gs->rows * sizeof(double), ALIGN);
  gs->rep = rc_arena_alloc(arena, gs->rows * sizeof(int), ALIGN);
  assert(ok && gs->flags && gs->ever && gs->wear && gs->rep); /* the size was checked */
  (void)ok;
  return gs;
}

/* The wear the group's units gain in the step: the increase of each unit's
 * weighted mean state on the model's wear scale, summed (the measure of the
 * library's greedy baseline). */
static double added_wear(const rc_greedy_seed_t *gs, size_t g) {
  const rc_model_t *m = &gs->model;
  double added = 0.0;
  for (size_t k = gs->first_dim[g]; k < gs->first_dim[g] + gs->dims[g]; k++) {
    added += m->ops->state_wear(m->self, k, rc_particles_state_mean(&gs->tmp, k)) -
             m->ops->state_wear(m->self, k, rc_particles_state_mean(&gs->cur, k));
  }
  return added;
}

/* For every subset some allowed configuration gives a group at depth d: the
 * particles short in that group after the step, and the wear it adds. */
static rc_status_t score_subsets(rc_greedy_seed_t *gs, const rc_improve_problem_t *prob, size_t d,
                                 uint64_t *group_steps) {
  const rc_model_t *m = &gs->model;
  const size_t t = prob->step0 + d;
  for (size_t r = 0; r < gs->rows; r++) {
    gs->rep[r] = -1;
  }
  for (size_t k = 0; k < prob->allowed_count[d]; k++) {
    const uint16_t c = prob->allowed[d][k];
    for (size_t g = 0; g < gs->groups; g++) {
      const size_t r = gs->offset[g] + m->ops->group_subset(m->self, c, g);
      gs->rep[r] = gs->rep[r] < 0 ? c : gs->rep[r];
    }
  }
  for (size_t g = 0; g < gs->groups; g++) {
    for (unsigned s = 0; s < gs->radix[g]; s++) {
      const size_t r = gs->offset[g] + s;
      if (gs->rep[r] < 0) {
        continue;
      }
      for (size_t k = gs->first_dim[g]; k < gs->first_dim[g] + gs->dims[g]; k++) {
        memcpy(gs->tmp.state[k], gs->cur.state[k], gs->n * sizeof(double));
      }
      rc_status_t st = m->ops->step_group(m->self, &gs->tmp, g, (size_t)gs->rep[r], prob->mission, t);
      if (st != RC_OK) {
        return st;
      }
      (*group_steps)++;
      unsigned char *flags = gs->flags + r * gs->n;
      memset(flags, 0, gs->n);
      m->ops->mark_short(m->self, &gs->tmp, (size_t)gs->rep[r], prob->mission, t, 1u << g, flags);
      gs->wear[r] = added_wear(gs, g);
    }
  }
  return RC_OK;
}

/* Add particle weight w to the step's shares (objective.h): short now,
 * short for the first time, short now or before (`ever`). */
static void add_shares(double sum[3], double w, int is_short, int ever) {
  sum[0] += is_short ? w : 0.0;
  sum[1] += is_short && !ever ? w : 0.0;
  sum[2] += is_short || ever ? w : 0.0;
}

static double shares_loss(const rc_improve_problem_t *prob, const double sum[3], double total) {
  return total > 0.0 ? rc_objective_step_loss(&prob->loss, sum[0] / total, sum[1] / total,
                                              sum[2] / total)
                     : 0.0;
}

/* The objective's loss of configuration c at the step, from the flags. */
static double loss_of(const rc_greedy_seed_t *gs, const rc_improve_problem_t *prob, uint16_t c) {
  const rc_model_t *m = &gs->model;
  const unsigned char *row[RC_MAX_GROUPS];
  for (size_t g = 0; g < gs->groups; g++) {
    row[g] = gs->flags + (gs->offset[g] + m->ops->group_subset(m->self, c, g)) * gs->n;
  }
  double sum[3] = {0.0, 0.0, 0.0}, total = 0.0;
  const double *w = prob->root->weight;
  for (size_t i = 0; i < gs->n; i++) {
    int is_short = 0;
    for (size_t g = 0; g < gs->groups && !is_short; g++) {
      is_short = row[g][i];
    }
    total += w[i];
    add_shares(sum, w[i], is_short, gs->ever[i]);
  }
  return shares_loss(prob, sum, total);
}

static double wear_of(const rc_greedy_seed_t *gs, uint16_t c) {
  double sum = 0.0;
  for (size_t g = 0; g < gs->groups; g++) {
    sum += gs->wear[gs->offset[g] + gs->model.ops->group_subset(gs->model.self, c, g)];
  }
  return sum;
}

/* Apply c to cur (every group) and mark the particles short under it. */
static rc_status_t apply(rc_greedy_seed_t *gs, const rc_improve_problem_t *prob, size_t d, uint16_t c,
                         uint64_t *group_steps) {
  const rc_model_t *m = &gs->model;
  for (size_t g = 0; g < gs->groups; g++) {
    rc_status_t st = m->ops->step_group(m->self, &gs->cur, g, c, prob->mission, prob->step0 + d);
    if (st != RC_OK) {
      return st;
    }
    (*group_steps)++;
    const unsigned char *row = gs->flags + (gs->offset[g] + m->ops->group_subset(m->self, c, g)) * gs->n;
    for (size_t i = 0; i < gs->n; i++) {
      gs->ever[i] |= row[i];
    }
  }
  return RC_OK;
}

rc_status_t rc_greedy_seed_run(rc_greedy_seed_t *gs, const rc_improve_problem_t *prob,
                               uint16_t *actions, double *ret, uint64_t *group_steps) {
  rc_status_t st = rc_particles_copy(&gs->cur, prob->root);
  st = st ? st : rc_particles_copy(&gs->tmp, prob->root); /* parameters for the group steps */
  memset(gs->ever, 0, gs->n);
  *ret = 0.0;
  int last = prob->previous;
  rc_history_t h;
  if (prob->constraints != NULL) {
    h = *prob->history;
  }
  for (size_t d = 0; st == RC_OK && d < prob->horizon; d++) {
    st = past_deadline(prob) ? RC_E_DEADLINE : score_subsets(gs, prob, d, group_steps);
    /* With constraints, only what the history admits (constraints.h). */
    const uint16_t *allowed = prob->allowed[d];
    size_t count = prob->allowed_count[d];
    uint16_t admitted[RC_MAX_CONFIGURATIONS];
    if (prob->constraints != NULL) {
      count = rc_constraints_filter(prob->constraints, &h, allowed, count, admitted);
      allowed = admitted;
    }
    double best_cost = INFINITY, best_wear = INFINITY;
    uint16_t best = allowed[0];
    for (size_t k = 0; st == RC_OK && k < count; k++) {
      const uint16_t c = allowed[k];
      const double penalty = last >= 0 && c != last ? prob->change_penalty : 0.0;
      const double cost = loss_of(gs, prob, c) + penalty;
      const double wear = wear_of(gs, c);
      if (cost < best_cost - TIE || (cost <= best_cost + TIE && wear < best_wear)) {
        best_cost = cost;
        best_wear = wear;
        best = c;
      }
    }
    if (st == RC_OK) {
      actions[d] = best;
      *ret -= best_cost;
      st = apply(gs, prob, d, best, group_steps);
      last = best;
      if (prob->constraints != NULL) {
        rc_history_push(prob->constraints, &h, best);
      }
    }
  }
  return st;
}

rc_status_t rc_greedy_seed_replay(rc_greedy_seed_t *gs, const rc_improve_problem_t *prob,
                                  const uint16_t *actions, double *ret, uint64_t *group_steps) {
  const rc_model_t *m = &gs->model;
  const unsigned all = (1u << gs->groups) - 1u;
  rc_status_t st = rc_particles_copy(&gs->cur, prob->root);
  memset(gs->ever, 0, gs->n);
  *ret = 0.0;
  int last = prob->previous;
  unsigned char *flags = gs->flags; /* the first row serves as scratch */
  for (size_t d = 0; st == RC_OK && d < prob->horizon; d++) {
    const size_t t = prob->step0 + d;
    st = past_deadline(prob) ? RC_E_DEADLINE : RC_OK;
    for (size_t g = 0; st == RC_OK && g < gs->groups; g++) {
      st = m->ops->step_group(m->self, &gs->cur, g, actions[d], prob->mission, t);
      (*group_steps)++;
    }
    memset(flags, 0, gs->n);
    m->ops->mark_short(m->self, &gs->cur, actions[d], prob->mission, t, all, flags);
    double sum[3] = {0.0, 0.0, 0.0}, total = 0.0;
    const double *w = prob->root->weight;
    for (size_t i = 0; i < gs->n; i++) {
      total += w[i];
      add_shares(sum, w[i], flags[i], gs->ever[i]);
      gs->ever[i] |= flags[i];
    }
    *ret -= shares_loss(prob, sum, total) +
            (last >= 0 && actions[d] != last ? prob->change_penalty : 0.0);
    last = actions[d];
  }
  return st;
}
