/* Local search on the planner's best sequence (improve.h). */

#include "improve.h"

#include "reconf/clock.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#define ALIGN 64
#define CHECKPOINTS (RC_MAX_STEPS + 1)
/* A trial must beat the incumbent by more than this (ties would cycle). */
#define GAIN 1e-12
/* At most this many recalled states per group (a power of two). */
#define RECALL_MAX_ENTRIES 4096u

struct rc_improver {
  rc_model_t model;
  size_t n, groups;
  int out_of_time; /* the run's deadline passed or its cancel came (out_of_time) */
  size_t first_dim[RC_MAX_GROUPS], dims[RC_MAX_GROUPS];
  /* The incumbent at the start of every depth d: every state (d x state_dim
   * x n doubles), the particles short on some step before d, the return of
   * the steps before d. */
  double *state;
  unsigned char *ever_short;
  double before[CHECKPOINTS];
  rc_particles_t trial; /* parameters of the root; states of the groups a trial changed */
  unsigned char *trial_short;
  unsigned char *step_short;
  uint16_t cand[RC_MAX_STEPS];
  /* For the summed risk: after[mask][d] is the weight of the particles short
   * in one of the groups of `mask` under the incumbent, summed over depths d
   * and later. A trial that changed only the other groups, from d on, has
   * at least that much loss still to come. */
  double after[1u << RC_MAX_GROUPS][CHECKPOINTS];
  double at[1u << RC_MAX_GROUPS][CHECKPOINTS]; /* the same, at depth d alone */
  /* The incumbent's shortfalls: for depth d and particle i, group_short[d * n
   * + i] has bit g set when group g is short there. A trial reads those of
   * the groups it did not change (their subsets and states are the
   * incumbent's) instead of testing them again. */
  unsigned char *group_short;
  /* The last trial's states of each group it changed, from the depth where
   * it changed the group (start) on: entry k holds the states after depth
   * start + k, stepped under subset[k]. A later trial that changes the group
   * at the same depth with the same subsets (consecutive configurations
   * often differ only in the other groups) copies them instead of stepping:
   * the same inputs give the same states. Valid for one incumbent. */
  struct {
    double *state;     /* CHECKPOINTS x dims x n */
    unsigned char *flags; /* CHECKPOINTS x n: the group's particles short after each entry */
    unsigned subset[CHECKPOINTS];
    size_t start, len; /* len 0: nothing cached */
  } path[RC_MAX_GROUPS];
  /* States of a group by its whole history, kept across trials, passes and
   * restarts of one run: a pass after an improvement in another group, and
   * a restart's replay of the part it did not kick, step the same histories
   * again, and the same history gives the same states. Direct-mapped per
   * group; an entry is checked against the history itself, the hash only
   * picks the slot. No entries: no store. */
  struct {
    size_t entries;          /* a power of two, or 0 */
    uint64_t *hash;          /* 0: empty */
    unsigned char *depth;    /* the entry's states are those after this depth */
    unsigned char *history;  /* entries x CHECKPOINTS: the group's subset at depths 0..depth */
    double *state;           /* entries x dims x n */
    unsigned char *flagged;  /* the entry's shortfall flags are known */
    unsigned char *flags;    /* entries x n: the group's particles short at that depth */
  } recall[RC_MAX_GROUPS];
  unsigned char *own_short; /* groups x n: a trial's changed group's particles short at the depth */
  double total_weight; /* the root's weights summed in particle order */
  rc_improve_stats_t stats;
  /* While kicking: stats.particle_steps may not pass this; a step that would
   * sets `spent` and fails with RC_E_DEADLINE, which ends the kicks. */
  uint64_t work_limit;
  int spent;
  unsigned idle_kicks; /* kicks in a row that gave back the incumbent */
};

static size_t align_up(size_t x) { return (x + ALIGN - 1) / ALIGN * ALIGN; }

size_t rc_improver_bytes(const rc_model_t *m) {
  const size_t n = m->particles;
  return align_up(sizeof(rc_improver_t)) +
         2 * align_up(CHECKPOINTS * m->state_dim * n * sizeof(double)) + RC_MAX_GROUPS * ALIGN +
         2 * align_up(CHECKPOINTS * n) + 2 * align_up(n) + align_up(RC_MAX_GROUPS * n) +
         m->ops->groups(m->self) * align_up(CHECKPOINTS * n) +
         rc_particles_bytes_dims(m->state_dim, m->param_dim, n) + 2 * ALIGN;
}

rc_improver_t *rc_improver_create(const rc_model_t *m, rc_arena_t *arena) {
  const size_t n = m->particles;
  if (rc_arena_remaining(arena, ALIGN) < rc_improver_bytes(m)) {
    return NULL;
  }
  rc_improver_t *imp = rc_arena_alloc(arena, sizeof *imp, ALIGN);
  memset(imp, 0, sizeof *imp);
  imp->model = *m;
  imp->n = n;
  imp->groups = m->ops->groups(m->self);
  for (size_t g = 0; g < imp->groups; g++) {
    imp->dims[g] = m->ops->group_states(m->self, g, &imp->first_dim[g]);
  }
  imp->state = rc_arena_alloc(arena, CHECKPOINTS * m->state_dim * n * sizeof(double), ALIGN);
  for (size_t g = 0; g < imp->groups; g++) {
    imp->path[g].state = rc_arena_alloc(arena, CHECKPOINTS * imp->dims[g] * n * sizeof(double), ALIGN);
    imp->path[g].flags = rc_arena_alloc(arena, CHECKPOINTS * n, ALIGN);
    assert(imp->path[g].state != NULL && imp->path[g].flags != NULL);
  }
  imp->ever_short = rc_arena_alloc(arena, CHECKPOINTS * n, ALIGN);
  imp->trial_short = rc_arena_alloc(arena, n, ALIGN);
  imp->step_short = rc_arena_alloc(arena, n, ALIGN);
  imp->group_short = rc_arena_alloc(arena, CHECKPOINTS * n, ALIGN);
  imp->own_short = rc_arena_alloc(arena, RC_MAX_GROUPS * n, ALIGN);
  const size_t set_bytes = rc_particles_bytes_dims(m->state_dim, m->param_dim, n);
  void *mem = rc_arena_alloc(arena, set_bytes, ALIGN);
  rc_status_t st = rc_particles_init_dims(&imp->trial, m->state_dim, m->param_dim, n, mem, set_bytes);
  assert(st == RC_OK && imp->state && imp->ever_short && imp->trial_short && imp->step_short &&
         imp->group_short && imp->own_short);
  (void)st;
  return imp;
}

void rc_improver_carve_recall(rc_improver_t *imp, rc_arena_t *arena, size_t max_bytes) {
  size_t per_entry = 0; /* one entry of every group */
  for (size_t g = 0; g < imp->groups; g++) {
    per_entry += imp->dims[g] * imp->n * sizeof(double) + sizeof(uint64_t) + 2 + CHECKPOINTS +
                 imp->n;
  }
  const size_t overhead = imp->groups * 6 * ALIGN;
  size_t entries = RECALL_MAX_ENTRIES;
  while (entries > 0 && (max_bytes < overhead || entries > (max_bytes - overhead) / per_entry)) {
    entries /= 2;
  }
  for (size_t g = 0; g < imp->groups && entries > 0; g++) {
    imp->recall[g].entries = entries;
    imp->recall[g].hash = rc_arena_alloc(arena, entries * sizeof(uint64_t), ALIGN);
    imp->recall[g].depth = rc_arena_alloc(arena, entries, ALIGN);
    imp->recall[g].history = rc_arena_alloc(arena, entries * CHECKPOINTS, ALIGN);
    imp->recall[g].state =
        rc_arena_alloc(arena, entries * imp->dims[g] * imp->n * sizeof(double), ALIGN);
    imp->recall[g].flagged = rc_arena_alloc(arena, entries, ALIGN);
    imp->recall[g].flags = rc_arena_alloc(arena, entries * imp->n, ALIGN);
    assert(imp->recall[g].hash && imp->recall[g].depth && imp->recall[g].history &&
           imp->recall[g].state && imp->recall[g].flagged && imp->recall[g].flags); /* sized above */
  }
}

static double *checkpoint(const rc_improver_t *imp, size_t d, size_t dim) {
  return imp->state + (d * imp->model.state_dim + dim) * imp->n;
}

static void copy_groups(rc_improver_t *imp, size_t d, unsigned groups, int into_checkpoint) {
  for (size_t g = 0; g < imp->groups; g++) {
    if ((groups >> g) & 1u) {
      for (size_t k = imp->first_dim[g]; k < imp->first_dim[g] + imp->dims[g]; k++) {
        double *ck = checkpoint(imp, d, k);
        if (into_checkpoint) {
          memcpy(ck, imp->trial.state[k], imp->n * sizeof(double));
        } else {
          memcpy(imp->trial.state[k], ck, imp->n * sizeof(double));
        }
      }
    }
  }
}

/* Groups whose subset differs between configurations a and b. */
static unsigned differing_groups(const rc_improver_t *imp, uint16_t a, uint16_t b) {
  unsigned mask = 0;
  for (size_t g = 0; g < imp->groups; g++) {
    if (imp->model.ops->group_subset(imp->model.self, a, g) !=
        imp->model.ops->group_subset(imp->model.self, b, g)) {
      mask |= 1u << g;
    }
  }
  return mask;
}

/* The loss of depth d: the shortfalls of the groups in `own` (those the
 * trial changed) from imp->own_short, set when each was stepped, the
 * others' those of the incumbent at depth d (group_short: they have its
 * subsets and states there). Updates `ever` (short on some step so far). */
static double step_loss(rc_improver_t *imp, const rc_improve_problem_t *prob, size_t d,
                        unsigned own, unsigned char *ever) {
  const unsigned others = ((1u << imp->groups) - 1u) & ~own;
  const unsigned char *bits = imp->group_short + d * imp->n;
  const unsigned char *own_rows[RC_MAX_GROUPS];
  size_t rows = 0;
  for (size_t g = 0; g < imp->groups; g++) {
    if ((own >> g) & 1u) {
      own_rows[rows++] = imp->own_short + g * imp->n;
    }
  }
  /* One pass, without branches: this runs for every depth of every trial. */
  double short_w = 0.0, first_w = 0.0, lost_w = 0.0;
  const double *w = prob->root->weight;
  for (size_t i = 0; i < imp->n; i++) {
    unsigned is_short = (bits[i] & others) != 0;
    for (size_t r = 0; r < rows; r++) {
      is_short |= own_rows[r][i];
    }
    const unsigned was = ever[i];
    short_w += is_short ? w[i] : 0.0;
    first_w += is_short && !was ? w[i] : 0.0;
    ever[i] = (unsigned char)(was | is_short);
    lost_w += was | is_short ? w[i] : 0.0;
  }
  const double total_w = imp->total_weight;
  if (!(total_w > 0.0)) {
    return 0.0;
  }
  return rc_objective_step_loss(&prob->loss, short_w / total_w, first_w / total_w,
                                lost_w / total_w);
}

static double change_cost(const rc_improve_problem_t *prob, int from, int to) {
  return from == to || from < 0 ? 0.0 : prob->change_penalty;
}

static rc_status_t step_trial(rc_improver_t *imp, const rc_improve_problem_t *prob, size_t d,
                              uint16_t action, unsigned groups) {
  for (size_t g = 0; g < imp->groups; g++) {
    if ((groups >> g) & 1u) {
      if (imp->stats.particle_steps + imp->n > imp->work_limit) {
        imp->spent = 1; /* checked before the step: the bound is never passed */
        return RC_E_DEADLINE;
      }
      rc_status_t st = imp->model.ops->step_group(imp->model.self, &imp->trial, g, action,
                                                  prob->mission, prob->step0 + d);
      if (st != RC_OK) {
        return st;
      }
      imp->stats.group_steps++;
      imp->stats.particle_steps += imp->n;
    }
  }
  return RC_OK;
}

/* Group g's subsets along seq[0..d] into h; returns its FNV-1a hash (never 0). */
static uint64_t group_history(const rc_improver_t *imp, size_t g, size_t d, const uint16_t *seq,
                              unsigned char *h) {
  uint64_t hash = 14695981039346656037ull;
  for (size_t e = 0; e <= d; e++) {
    h[e] = (unsigned char)imp->model.ops->group_subset(imp->model.self, seq[e], g);
    hash = (hash ^ h[e]) * 1099511628211ull;
  }
  return hash | 1u;
}

/* Step the trial's group g at depth d, where its history is seq[0..d]: the
 * recalled states of that history when there are, else stepped and kept.
 * *slot (if not NULL) is the entry that now holds that history, or
 * NO_SLOT. */
#define NO_SLOT SIZE_MAX
static rc_status_t step_recalled(rc_improver_t *imp, const rc_improve_problem_t *prob, size_t g,
                                 size_t d, const uint16_t *seq, size_t *slot_out) {
  if (slot_out != NULL) {
    *slot_out = NO_SLOT;
  }
  if (imp->recall[g].entries == 0) {
    return step_trial(imp, prob, d, seq[d], 1u << g);
  }
  unsigned char h[CHECKPOINTS];
  const uint64_t hash = group_history(imp, g, d, seq, h);
  const size_t slot = (size_t)hash & (imp->recall[g].entries - 1);
  const size_t block = imp->dims[g] * imp->n;
  double *kept = imp->recall[g].state + slot * block;
  unsigned char *kept_history = imp->recall[g].history + slot * CHECKPOINTS;
  if (imp->recall[g].hash[slot] == hash && imp->recall[g].depth[slot] == d &&
      memcmp(kept_history, h, d + 1) == 0) {
    for (size_t k = 0; k < imp->dims[g]; k++) {
      memcpy(imp->trial.state[imp->first_dim[g] + k], kept + k * imp->n, imp->n * sizeof(double));
    }
    if (slot_out != NULL) {
      *slot_out = slot;
    }
    return RC_OK;
  }
  rc_status_t st = step_trial(imp, prob, d, seq[d], 1u << g);
  if (st == RC_OK) {
    for (size_t k = 0; k < imp->dims[g]; k++) {
      memcpy(kept + k * imp->n, imp->trial.state[imp->first_dim[g] + k], imp->n * sizeof(double));
    }
    imp->recall[g].hash[slot] = hash;
    imp->recall[g].depth[slot] = (unsigned char)d;
    imp->recall[g].flagged[slot] = 0;
    memcpy(kept_history, h, d + 1);
    if (slot_out != NULL) {
      *slot_out = slot;
    }
  }
  return st;
}

/* imp->own_short's row for group g: its particles short at depth d under
 * `action` on the trial set, from the recall entry `slot` when it has them
 * (the same history gives the same states and so the same shortfalls). */
static void note_own_shortfalls(rc_improver_t *imp, const rc_improve_problem_t *prob, size_t g,
                                size_t d, uint16_t action, size_t slot) {
  unsigned char *flags = imp->own_short + g * imp->n;
  unsigned char *kept = slot == NO_SLOT ? NULL : imp->recall[g].flags + slot * imp->n;
  if (kept != NULL && imp->recall[g].flagged[slot]) {
    memcpy(flags, kept, imp->n);
    return;
  }
  memset(flags, 0, imp->n);
  imp->model.ops->mark_short(imp->model.self, &imp->trial, action, prob->mission,
                             prob->step0 + d, 1u << g, flags);
  if (kept != NULL) {
    memcpy(kept, flags, imp->n);
    imp->recall[g].flagged[slot] = 1;
  }
}

static void forget_recalled(rc_improver_t *imp) {
  for (size_t g = 0; g < imp->groups; g++) {
    if (imp->recall[g].entries) {
      memset(imp->recall[g].hash, 0, imp->recall[g].entries * sizeof(uint64_t));
    }
  }
}

static void forget_paths(rc_improver_t *imp) {
  for (size_t g = 0; g < imp->groups; g++) {
    imp->path[g].len = 0;
  }
}

static double *path_entry(const rc_improver_t *imp, size_t g, size_t k, size_t dim) {
  return imp->path[g].state + (k * imp->dims[g] + (dim - imp->first_dim[g])) * imp->n;
}

/* Step the trial's group g at depth d under `action` (the group changed at
 * depth `start`, and `reuse` says whether the cached path still agrees with
 * this trial up to d): from the cache when it can, else stepped and cached. */
static rc_status_t step_changed_group(rc_improver_t *imp, const rc_improve_problem_t *prob,
                                      size_t g, size_t d, uint16_t action, int *reuse) {
  const unsigned s = imp->model.ops->group_subset(imp->model.self, action, g);
  const size_t k = d - imp->path[g].start;
  *reuse = *reuse && k < imp->path[g].len && imp->path[g].subset[k] == s;
  for (size_t dim = imp->first_dim[g]; *reuse && dim < imp->first_dim[g] + imp->dims[g]; dim++) {
    memcpy(imp->trial.state[dim], path_entry(imp, g, k, dim), imp->n * sizeof(double));
  }
  unsigned char *flags = imp->own_short + g * imp->n;
  unsigned char *path_flags = imp->path[g].flags + k * imp->n;
  if (*reuse) {
    memcpy(flags, path_flags, imp->n);
    return RC_OK;
  }
  size_t slot;
  rc_status_t st = step_recalled(imp, prob, g, d, imp->cand, &slot);
  for (size_t dim = imp->first_dim[g]; st == RC_OK && dim < imp->first_dim[g] + imp->dims[g];
       dim++) {
    memcpy(path_entry(imp, g, k, dim), imp->trial.state[dim], imp->n * sizeof(double));
  }
  if (st == RC_OK) {
    note_own_shortfalls(imp, prob, g, d, action, slot);
    memcpy(path_flags, flags, imp->n);
  }
  imp->path[g].subset[k] = s;
  imp->path[g].len = k + 1; /* what followed came from another path */
  return st;
}

/* The incumbent's shortfalls at depth d, group by group, into
 * imp->group_short (the trial set holds the incumbent's states at the end of
 * depth d), and for the summed risk imp->at[.][d]: for every group mask, the
 * weight of the particles short at depth d in one of its groups. */
static void note_group_shortfalls(rc_improver_t *imp, const rc_improve_problem_t *prob, size_t d,
                                  uint16_t action) {
  const rc_model_t *m = &imp->model;
  unsigned char *bits = imp->group_short + d * imp->n;
  memset(bits, 0, imp->n);
  for (size_t g = 0; g < imp->groups; g++) {
    memset(imp->step_short, 0, imp->n);
    m->ops->mark_short(m->self, &imp->trial, action, prob->mission, prob->step0 + d, 1u << g,
                       imp->step_short);
    for (size_t i = 0; i < imp->n; i++) {
      bits[i] |= (unsigned char)(imp->step_short[i] << g);
    }
  }
  if (prob->objective != RC_OBJECTIVE_SUMMED_RISK) {
    return;
  }
  const unsigned masks = 1u << imp->groups;
  double total_w = 0.0;
  for (unsigned mask = 0; mask < masks; mask++) {
    imp->at[mask][d] = 0.0;
  }
  for (size_t i = 0; i < imp->n; i++) {
    const double w = prob->root->weight[i];
    total_w += w;
    for (unsigned mask = 1; mask < masks && bits[i]; mask++) {
      imp->at[mask][d] += (bits[i] & mask) ? w : 0.0;
    }
  }
  for (unsigned mask = 0; mask < masks; mask++) {
    imp->at[mask][d] = total_w > 0.0 ? imp->at[mask][d] / total_w : 0.0;
  }
}

/* The trial set's group g at the end of depth d, for a rebuild: the old
 * checkpoint where the group is unchanged there, the last trial's path where
 * it has one, else stepped. */
static rc_status_t rebuild_group(rc_improver_t *imp, const rc_improve_problem_t *prob, size_t g,
                                 size_t d, const uint16_t *actions, unsigned changed) {
  const size_t k = d - imp->path[g].start;
  if (!((changed >> g) & 1u) || d < imp->path[g].start) {
    copy_groups(imp, d + 1, 1u << g, 0);
    return RC_OK;
  }
  if (k < imp->path[g].len) {
    for (size_t dim = imp->first_dim[g]; dim < imp->first_dim[g] + imp->dims[g]; dim++) {
      memcpy(imp->trial.state[dim], path_entry(imp, g, k, dim), imp->n * sizeof(double));
    }
    return RC_OK;
  }
  return step_recalled(imp, prob, g, d, actions, NULL);
}

/* Recompute the checkpoints after depth `from` for actions, which differ
 * from the old incumbent only in the groups of `changed` (all of them for a
 * first build, with no paths). */
static rc_status_t rebuild(rc_improver_t *imp, const rc_improve_problem_t *prob,
                           const uint16_t *actions, size_t from, unsigned changed) {
  const unsigned all = (1u << imp->groups) - 1u;
  const unsigned masks = 1u << imp->groups;
  copy_groups(imp, from, all, 0);
  for (size_t d = from; d < prob->horizon; d++) {
    rc_status_t st = RC_OK;
    for (size_t g = 0; st == RC_OK && g < imp->groups; g++) {
      st = rebuild_group(imp, prob, g, d, actions, changed);
    }
    if (st != RC_OK) {
      return st;
    }
    note_group_shortfalls(imp, prob, d, actions[d]);
    copy_groups(imp, d + 1, changed, 1);
    unsigned char *ever = imp->ever_short + (d + 1) * imp->n;
    memcpy(ever, imp->ever_short + d * imp->n, imp->n);
    const int last = d ? actions[d - 1] : prob->previous;
    imp->before[d + 1] = imp->before[d] - step_loss(imp, prob, d, 0, ever) -
                         change_cost(prob, last, actions[d]);
  }
  /* Every suffix sum: those before `from` include the new steps too. */
  const int summed = prob->objective == RC_OBJECTIVE_SUMMED_RISK;
  for (unsigned mask = 0; mask < masks; mask++) {
    imp->after[mask][prob->horizon] = 0.0;
    for (size_t d = prob->horizon; d-- > 0;) {
      /* no such bound for the other objective */
      imp->after[mask][d] = summed ? imp->at[mask][d] + imp->after[mask][d + 1] : 0.0;
    }
  }
  return RC_OK;
}

/* Group g is not stepped at depth d of a trial: its states there stay those
 * of an earlier depth, which meet the step anyway (the group is safe there),
 * and the cached path ends before d. */
static void skip_safe_step(rc_improver_t *imp, size_t g, size_t d, int *reuse) {
  const size_t k = d - imp->path[g].start;
  memset(imp->own_short + g * imp->n, 0, imp->n); /* a safe group is never short */
  imp->path[g].len = imp->path[g].len < k ? imp->path[g].len : k;
  *reuse = 0;
}

/* One past the last depth from d on where group g can fall short under
 * imp->cand (d when there is none): past it the group's states decide no
 * loss of the trial, so it need not be stepped there (a trial that is
 * adopted is rebuilt in full, so the checkpoints stay exact). */
static size_t needed_until(const rc_improver_t *imp, const rc_improve_problem_t *prob, size_t g,
                           size_t d) {
  if (!prob->skip_safe) {
    return prob->horizon;
  }
  const rc_model_t *m = &imp->model;
  for (size_t e = prob->horizon; e > d; e--) {
    if (!m->ops->group_safe(m->self, g, imp->cand[e - 1], prob->mission, prob->step0 + e - 1)) {
      return e;
    }
  }
  return d;
}

/* The return of imp->cand, which equals `actions` before depth `from` and
 * after depth `last_change`, or -INFINITY as soon as it cannot beat `best`:
 * past the last change, the groups it left alone still lose what the
 * incumbent loses in them. */
static rc_status_t trial_return(rc_improver_t *imp, const rc_improve_problem_t *prob,
                                const uint16_t *actions, size_t from, size_t last_change,
                                double best, double *ret) {
  const unsigned all = (1u << imp->groups) - 1u;
  imp->stats.trials++;
  memcpy(imp->trial_short, imp->ever_short + from * imp->n, imp->n);
  double acc = imp->before[from];
  unsigned own = 0; /* groups whose history the trial changed */
  int reuse[RC_MAX_GROUPS];
  size_t until[RC_MAX_GROUPS]; /* needed_until for the groups of `own` */
  int last = from ? imp->cand[from - 1] : prob->previous;
  for (size_t d = from; d < prob->horizon; d++) {
    const unsigned fresh = differing_groups(imp, imp->cand[d], actions[d]) & ~own;
    copy_groups(imp, d, fresh, 0);
    own |= fresh;
    rc_status_t st = RC_OK;
    for (size_t g = 0; st == RC_OK && g < imp->groups; g++) {
      if ((fresh >> g) & 1u) {
        reuse[g] = imp->path[g].start == d;
        imp->path[g].len = reuse[g] ? imp->path[g].len : 0;
        imp->path[g].start = d;
        until[g] = needed_until(imp, prob, g, d);
      }
      if (((own >> g) & 1u) && d < until[g]) {
        st = step_changed_group(imp, prob, g, d, imp->cand[d], &reuse[g]);
      } else if ((own >> g) & 1u) {
        skip_safe_step(imp, g, d, &reuse[g]);
      }
    }
    if (st != RC_OK) {
      return st;
    }
    acc -= step_loss(imp, prob, d, own, imp->trial_short) +
           change_cost(prob, last, imp->cand[d]);
    last = imp->cand[d];
    const double still = d >= last_change ? imp->after[all & ~own][d + 1] : 0.0;
    if (!(acc - still > best + GAIN)) { /* later losses only lower it */
      *ret = -INFINITY;
      return RC_OK;
    }
  }
  *ret = acc;
  return RC_OK;
}

static int is_allowed(const rc_improve_problem_t *prob, size_t d, uint16_t c) {
  for (size_t k = 0; k < prob->allowed_count[d]; k++) {
    if (prob->allowed[d][k] == c) {
      return 1;
    }
  }
  return 0;
}

/* Once out of time, out for the rest of the run: the passes' outer loops
 * then end without reading the clock again at every depth. */
static int out_of_time(rc_improver_t *imp, const rc_improve_problem_t *prob) {
  if (!imp->out_of_time) {
    const int cancelled =
        prob->cancel != NULL && atomic_load_explicit(prob->cancel, memory_order_relaxed);
    /* the clock is read only when no cancel came, as before: tests count reads */
    imp->stats.timed_out =
        !cancelled && prob->deadline_s > 0.0 && rc_clock_now_s(prob->clock) >= prob->deadline_s;
    imp->out_of_time = cancelled || imp->stats.timed_out;
  }
  return imp->out_of_time;
}

/* Try imp->cand (equal to actions before `from`); adopt it if better. */
/* Non-zero when a trial changing the groups of `changed` from depth `from`
 * on cannot improve: with the summed risk and no change penalty, if none of
 * them is ever short in the incumbent from there on, the incumbent's losses
 * are all the other groups', which the trial leaves as they are. */
static int cannot_improve(const rc_improver_t *imp, const rc_improve_problem_t *prob,
                          unsigned changed, size_t from) {
  if (prob->objective != RC_OBJECTIVE_SUMMED_RISK || prob->change_penalty != 0.0) {
    return 0;
  }
  for (size_t g = 0; g < imp->groups; g++) {
    if (((changed >> g) & 1u) && imp->after[1u << g][from] > 0.0) {
      return 0;
    }
  }
  return 1;
}

static rc_status_t try_candidate(rc_improver_t *imp, const rc_improve_problem_t *prob,
                                 uint16_t *actions, size_t from, double *ret, int *improved) {
  size_t last_change = from;
  unsigned changed = 0;
  for (size_t d = from; d < prob->horizon; d++) {
    last_change = imp->cand[d] != actions[d] ? d : last_change;
    changed |= differing_groups(imp, imp->cand[d], actions[d]);
  }
  if (cannot_improve(imp, prob, changed, from) ||
      (prob->constraints != NULL &&
       !rc_constraints_sequence_ok(prob->constraints, prob->history, imp->cand, prob->horizon,
                                   prob->allowed, prob->allowed_count))) {
    imp->stats.skipped++; /* or it breaks a reconfiguration constraint */
    return RC_OK;
  }
  double r;
  rc_status_t st = trial_return(imp, prob, actions, from, last_change, *ret, &r);
  if (st == RC_OK && r > *ret + GAIN) {
    memcpy(actions + from, imp->cand + from, (prob->horizon - from) * sizeof *actions);
    *ret = r;
    *improved = 1;
    imp->stats.improvements++;
    st = rebuild(imp, prob, actions, from, changed);
    forget_paths(imp); /* they started from the old incumbent's states */
  }
  return st;
}

/* Every other allowed configuration at every depth, latest depth first
 * (their trials are the shortest). */
static rc_status_t change_pass(rc_improver_t *imp, const rc_improve_problem_t *prob,
                               uint16_t *actions, double *ret, int *improved) {
  rc_status_t st = RC_OK;
  for (size_t d = prob->horizon; st == RC_OK && d-- > 0;) {
    for (size_t k = 0; st == RC_OK && k < prob->allowed_count[d] && !out_of_time(imp, prob); k++) {
      const uint16_t c = prob->allowed[d][k];
      if (c == actions[d]) {
        continue;
      }
      memcpy(imp->cand, actions, prob->horizon * sizeof *actions);
      imp->cand[d] = c;
      st = try_candidate(imp, prob, actions, d, ret, improved);
    }
  }
  return st;
}

/* One configuration over a run of 2 to MAX_RUN depths, where allowed. */
#define MAX_RUN 4

static rc_status_t run_pass(rc_improver_t *imp, const rc_improve_problem_t *prob,
                            uint16_t *actions, double *ret, int *improved) {
  rc_status_t st = RC_OK;
  for (size_t d = prob->horizon; st == RC_OK && d-- > 0;) {
    for (size_t k = 0; st == RC_OK && k < prob->allowed_count[d] && !out_of_time(imp, prob); k++) {
      const uint16_t c = prob->allowed[d][k];
      memcpy(imp->cand, actions, prob->horizon * sizeof *actions);
      size_t changed = actions[d] != c;
      imp->cand[d] = c;
      for (size_t u = d + 1; st == RC_OK && u < prob->horizon && u < d + MAX_RUN; u++) {
        if (!is_allowed(prob, u, c)) {
          break;
        }
        changed += actions[u] != c;
        imp->cand[u] = c;
        if (changed >= 2) { /* one change alone is the change pass's */
          st = try_candidate(imp, prob, actions, d, ret, improved);
          if (*improved) {
            break;
          }
        }
      }
      if (*improved) {
        break;
      }
    }
  }
  return st;
}

/* One group's subsets changed at two adjacent depths together (the other
 * groups as they are): moves that help only as a pair, such as resting two
 * motors in turn. */
static rc_status_t pair_pass(rc_improver_t *imp, const rc_improve_problem_t *prob,
                             uint16_t *actions, double *ret, int *improved) {
  rc_status_t st = RC_OK;
  for (size_t d = prob->horizon - 1; st == RC_OK && !*improved && d-- > 0;) {
    for (size_t g = 0; st == RC_OK && !*improved && g < imp->groups; g++) {
      for (size_t i = 0; st == RC_OK && !*improved && i < prob->allowed_count[d]; i++) {
        const uint16_t a = prob->allowed[d][i];
        if (differing_groups(imp, a, actions[d]) != 1u << g) {
          continue;
        }
        for (size_t j = 0; st == RC_OK && !*improved && j < prob->allowed_count[d + 1] &&
                           !out_of_time(imp, prob);
             j++) {
          const uint16_t b = prob->allowed[d + 1][j];
          if (differing_groups(imp, b, actions[d + 1]) != 1u << g) {
            continue;
          }
          memcpy(imp->cand, actions, prob->horizon * sizeof *actions);
          imp->cand[d] = a;
          imp->cand[d + 1] = b;
          st = try_candidate(imp, prob, actions, d, ret, improved);
        }
      }
    }
  }
  return st;
}

/* Non-zero when configurations a and b differ in exactly one group, *g. */
static int one_group_changed(const rc_improver_t *imp, uint16_t a, uint16_t b, size_t *g) {
  const unsigned diff = differing_groups(imp, a, b);
  if (diff == 0 || (diff & (diff - 1u)) != 0) {
    return 0;
  }
  *g = 0;
  while (!((diff >> *g) & 1u)) {
    (*g)++;
  }
  return 1;
}

/* The configuration allowed at depth d that is `base` with group g's
 * subset replaced by `subset`, or -1 when none is. */
static int with_group_subset(const rc_improver_t *imp, const rc_improve_problem_t *prob, size_t d,
                             uint16_t base, size_t g, unsigned subset) {
  const unsigned others = ~(1u << g);
  for (size_t k = 0; k < prob->allowed_count[d]; k++) {
    const uint16_t c = prob->allowed[d][k];
    if (imp->model.ops->group_subset(imp->model.self, c, g) == subset &&
        (differing_groups(imp, c, base) & others) == 0) {
      return c;
    }
  }
  return -1;
}

/* One group's subset replaced by another at every step from d on where the
 * group has it, the other groups as they are: the same work given to other
 * units wherever it comes (resting E1 instead of E2 on every other step),
 * which a run cannot reach when those steps are not adjacent. */
static rc_status_t substitution_pass(rc_improver_t *imp, const rc_improve_problem_t *prob,
                                     uint16_t *actions, double *ret, int *improved) {
  rc_status_t st = RC_OK;
  for (size_t d = prob->horizon; st == RC_OK && !*improved && d-- > 0;) {
    for (size_t i = 0;
         st == RC_OK && !*improved && i < prob->allowed_count[d] && !out_of_time(imp, prob); i++) {
      size_t g;
      if (!one_group_changed(imp, prob->allowed[d][i], actions[d], &g)) {
        continue;
      }
      const unsigned old = imp->model.ops->group_subset(imp->model.self, actions[d], g);
      const unsigned subset = imp->model.ops->group_subset(imp->model.self, prob->allowed[d][i], g);
      memcpy(imp->cand, actions, prob->horizon * sizeof *actions);
      size_t changed = 0;
      for (size_t u = d; u < prob->horizon; u++) {
        const int c = imp->model.ops->group_subset(imp->model.self, actions[u], g) == old
                          ? with_group_subset(imp, prob, u, actions[u], g, subset)
                          : -1;
        if (c >= 0) {
          imp->cand[u] = (uint16_t)c;
          changed++;
        }
      }
      if (changed >= 2) { /* one step alone is the change pass's */
        st = try_candidate(imp, prob, actions, d, ret, improved);
      }
    }
  }
  return st;
}

/* The configurations of two depths exchanged, where both are allowed. */
static rc_status_t swap_pass(rc_improver_t *imp, const rc_improve_problem_t *prob,
                             uint16_t *actions, double *ret, int *improved) {
  rc_status_t st = RC_OK;
  for (size_t d = prob->horizon; st == RC_OK && d-- > 0;) {
    for (size_t u = d + 1; st == RC_OK && u < prob->horizon && !out_of_time(imp, prob); u++) {
      if (actions[d] == actions[u] || !is_allowed(prob, d, actions[u]) ||
          !is_allowed(prob, u, actions[d])) {
        continue;
      }
      memcpy(imp->cand, actions, prob->horizon * sizeof *actions);
      imp->cand[d] = actions[u];
      imp->cand[u] = actions[d];
      st = try_candidate(imp, prob, actions, d, ret, improved);
    }
  }
  return st;
}

/* One group's subsets exchanged between two depths, the other groups as
 * they are: one unit's rest moved from one step to another. The whole swap
 * cannot do that where the configurations differ in other groups too, and
 * where they differ in one group alone it is the same move. */
static rc_status_t group_swap_pass(rc_improver_t *imp, const rc_improve_problem_t *prob,
                                   uint16_t *actions, double *ret, int *improved) {
  rc_status_t st = RC_OK;
  for (size_t d = prob->horizon; st == RC_OK && d-- > 0;) {
    for (size_t u = d + 1; st == RC_OK && u < prob->horizon && !out_of_time(imp, prob); u++) {
      const unsigned differ = differing_groups(imp, actions[d], actions[u]);
      if ((differ & (differ - 1u)) == 0) {
        continue; /* at most one group differs: the whole swap's move */
      }
      for (size_t g = 0; st == RC_OK && g < imp->groups; g++) {
        if (!((differ >> g) & 1u)) {
          continue;
        }
        const unsigned at_d = imp->model.ops->group_subset(imp->model.self, actions[d], g);
        const unsigned at_u = imp->model.ops->group_subset(imp->model.self, actions[u], g);
        const int cd = with_group_subset(imp, prob, d, actions[d], g, at_u);
        const int cu = with_group_subset(imp, prob, u, actions[u], g, at_d);
        if (cd >= 0 && cu >= 0) {
          memcpy(imp->cand, actions, prob->horizon * sizeof *actions);
          imp->cand[d] = (uint16_t)cd;
          imp->cand[u] = (uint16_t)cu;
          st = try_candidate(imp, prob, actions, d, ret, improved);
        }
      }
    }
  }
  return st;
}

/* Rebuild the checkpoints of actions from scratch; *ret its exact return. */
static rc_status_t start_from(rc_improver_t *imp, const rc_improve_problem_t *prob,
                              const uint16_t *actions, double *ret) {
  memset(imp->ever_short, 0, imp->n);
  /* Rebuild every group from the root: a path's start left from an earlier
   * trial would make rebuild_group copy the checkpoints before it, which
   * may be another sequence's (an earlier restart's). */
  for (size_t g = 0; g < imp->groups; g++) {
    imp->path[g].start = 0;
    imp->path[g].len = 0;
  }
  imp->before[0] = 0.0;
  rc_status_t st = rebuild(imp, prob, actions, 0, (1u << imp->groups) - 1u);
  *ret = st == RC_OK ? imp->before[prob->horizon] : *ret;
  return st;
}

/* Passes until none improves actions (whose checkpoints are built) or time
 * is out: every move kind over the whole sequence. */
static rc_status_t descend(rc_improver_t *imp, const rc_improve_problem_t *prob,
                           uint16_t *actions, double *ret) {
  rc_status_t st = RC_OK;
  for (int improved = 1; st == RC_OK && improved && !out_of_time(imp, prob);) {
    improved = 0;
    st = change_pass(imp, prob, actions, ret, &improved);
    if (st == RC_OK && !improved) {
      st = swap_pass(imp, prob, actions, ret, &improved);
    }
    if (st == RC_OK && !improved && imp->groups > 1) {
      st = group_swap_pass(imp, prob, actions, ret, &improved);
    }
    if (st == RC_OK && !improved) {
      st = run_pass(imp, prob, actions, ret, &improved);
    }
    if (st == RC_OK && !improved && prob->horizon > 1) {
      st = pair_pass(imp, prob, actions, ret, &improved);
    }
    if (st == RC_OK && !improved && prob->horizon > 1) {
      st = substitution_pass(imp, prob, actions, ret, &improved);
    }
  }
  return st;
}

/* A kick: a window of 1 to KICK_SPAN depths at a random place set to random
 * allowed configurations (one for the whole window, or one per depth), so
 * that the next descent starts outside the incumbent's basin. */
#define KICK_SPAN 4
/* The floor of kicks (min_kicks) may spend this many times the work before
 * them, where the share allows less. */
#define FLOOR_SHARE 1.0
/* Kicks in a row that gave back the incumbent (the rules, or a step with a
 * single configuration, undid them) before the kicks stop: where the rules
 * leave no move, such a kick's descent costs no particle step, so the work
 * bound alone would let it run up to `kicks` times. A kick that changes a
 * step with two choices gives the incumbent with probability at most 1/2,
 * so where every step has a choice 32 in a row happen once in 4e9; where a
 * few steps alone have one, the kicks stop sooner, and those steps are what
 * the descent's moves cover. */
#define MAX_IDLE_KICKS 32

static void kick(const rc_improve_problem_t *prob, uint16_t *actions) {
  rc_rng_t *rng = prob->rng;
  const size_t d = rc_rng_below(rng, (uint32_t)prob->horizon);
  const size_t room = prob->horizon - d < KICK_SPAN ? prob->horizon - d : KICK_SPAN;
  const size_t len = 1 + rc_rng_below(rng, (uint32_t)room);
  const int one = rc_rng_below(rng, 2) == 0; /* one configuration for the whole window */
  uint16_t c = prob->allowed[d][rc_rng_below(rng, (uint32_t)prob->allowed_count[d])];
  for (size_t u = d; u < d + len; u++) {
    if (!one || !is_allowed(prob, u, c)) {
      c = prob->allowed[u][rc_rng_below(rng, (uint32_t)prob->allowed_count[u])];
    }
    actions[u] = c;
  }
  if (prob->constraints != NULL) { /* the steps the rules then forbid: stay, or the first admitted */
    rc_constraints_repair(prob->constraints, prob->history, actions, prob->horizon,
                          prob->allowed, prob->allowed_count);
  }
}

/* Kick the incumbent and descend from there to a local optimum of every
 * move; adopt it when it is better. The checkpoints then hold the trial's
 * states whether or not it was adopted: nothing reads them before the next
 * start_from. */
static rc_status_t kick_once(rc_improver_t *imp, const rc_improve_problem_t *prob,
                             uint16_t *actions, double *ret) {
  uint16_t trial[RC_MAX_STEPS];
  memcpy(trial, actions, prob->horizon * sizeof *trial);
  kick(prob, trial);
  imp->stats.kicks++;
  /* A kick that gives back the incumbent is still descended (a descent from
   * a local optimum tries one round and finds nothing), so that plans stay
   * what they were; it is counted, and MAX_IDLE_KICKS in a row end the
   * restarts. */
  const int idle = memcmp(trial, actions, prob->horizon * sizeof *trial) == 0;
  imp->idle_kicks = idle ? imp->idle_kicks + 1 : 0;
  double r = -INFINITY;
  rc_status_t st = start_from(imp, prob, trial, &r);
  st = st ? st : descend(imp, prob, trial, &r);
  if (st == RC_E_DEADLINE && imp->spent) {
    st = RC_OK; /* the work bound stopped it: r is still trial's exact return */
  }
  if (st == RC_OK && r > *ret + GAIN) {
    memcpy(actions, trial, prob->horizon * sizeof *trial);
    *ret = r;
    imp->stats.kick_wins++;
  }
  return st;
}

/* `share` times the work before the kicks (the caller's and the first
 * descent's), or UINT64_MAX when prob has no work bound. */
static uint64_t share_of_work(const rc_improve_problem_t *prob, uint64_t first, double share) {
  const double bound = share * ((double)prob->work_before + (double)first);
  return prob->kick_share > 0.0 && bound < 1.8e19 ? (uint64_t)bound : UINT64_MAX;
}

static uint64_t saturating_add(uint64_t a, uint64_t b) {
  return b > UINT64_MAX - a ? UINT64_MAX : a + b;
}

rc_status_t rc_improver_run(rc_improver_t *imp, const rc_improve_problem_t *prob,
                            uint16_t *actions, double *ret, rc_improve_stats_t *stats) {
  memset(&imp->stats, 0, sizeof imp->stats);
  imp->out_of_time = 0;
  forget_recalled(imp); /* they were another root's */
  imp->total_weight = 0.0;
  for (size_t i = 0; i < imp->n; i++) {
    imp->total_weight += prob->root->weight[i];
  }
  rc_status_t st = rc_particles_copy(&imp->trial, prob->root);
  if (st != RC_OK) {
    return st;
  }
  copy_groups(imp, 0, (1u << imp->groups) - 1u, 1); /* checkpoint 0: the root's states */
  imp->work_limit = UINT64_MAX;
  imp->spent = 0;
  const double started_s = rc_clock_now_s(NULL);
  st = start_from(imp, prob, actions, ret);
  st = st ? st : descend(imp, prob, actions, ret);
  const double descended_s = rc_clock_now_s(NULL);
  /* The kicks' work bound: a share of everything before them, counted in
   * particle group steps (deterministic, unlike time). */
  const uint64_t first = imp->stats.particle_steps;
  imp->stats.kick_limit = share_of_work(prob, first, prob->kick_share);
  const uint64_t limit = saturating_add(first, imp->stats.kick_limit);
  /* The first min_kicks may spend up to all the work before them: where the
   * search before them was cheap, a share of it buys too few restarts to
   * count on, and a decision's work at most doubles. */
  const uint64_t floor_limit = saturating_add(
      first, share_of_work(prob, first, fmax(prob->kick_share, FLOOR_SHARE)));
  /* Iterated local search: kicks while the plan has a loss to remove. */
  imp->idle_kicks = 0;
  for (unsigned k = 0; st == RC_OK && prob->rng != NULL && k < prob->kicks && *ret < 0.0 &&
                       !imp->spent && imp->idle_kicks < MAX_IDLE_KICKS && !out_of_time(imp, prob);
       k++) {
    imp->work_limit = k < prob->min_kicks ? floor_limit : limit;
    if (imp->stats.particle_steps >= imp->work_limit) {
      break; /* the floor's kicks spent the share already */
    }
    st = kick_once(imp, prob, actions, ret);
  }
  imp->stats.kick_work = imp->stats.particle_steps - first;
  imp->stats.descent_seconds = descended_s - started_s;
  imp->stats.kick_seconds = rc_clock_now_s(NULL) - descended_s;
  if (stats != NULL) {
    *stats = imp->stats;
  }
  return st;
}
