/* Rollout policies (rollout.h). They choose among a step's allowed
 * configurations through the model interface only:
 * - uniform: any allowed configuration, uniformly;
 * - feasible: uniformly among those whose every group meets the step on the
 *   point estimate (the rollout set's mean), else the model's fallback;
 * - standard: the model's fallback (all units, when allowed);
 * - balanced: a group that cannot fall short this step with all its units
 *   running runs them all (resting its units buys nothing this step and the
 *   planner then needs none of its states); among the allowed configurations
 *   that do that, the one whose other groups meet the step on the point
 *   estimate with the least worst unit wear after the step, which spends
 *   the healthiest redundant units first; if none meets the step, the one
 *   of them that runs the most units. */
#include "reconf/rollout.h"

#include <assert.h>
#include <math.h>
#include <string.h>

static const char *const policy_names[RC_ROLLOUT_POLICIES] = {"uniform", "feasible", "standard",
                                                              "balanced"};

rc_status_t rc_rollout_policy_parse(const char *name, rc_rollout_policy_t *out) {
  if (name == NULL || out == NULL) {
    return RC_E_INVALID_ARG;
  }
  for (int i = 0; i < RC_ROLLOUT_POLICIES; i++) {
    if (strcmp(name, policy_names[i]) == 0) {
      *out = (rc_rollout_policy_t)i;
      return RC_OK;
    }
  }
  return RC_E_NOT_FOUND;
}

const char *rc_rollout_policy_name(rc_rollout_policy_t policy) {
  return policy < RC_ROLLOUT_POLICIES ? policy_names[policy] : "?";
}

int rc_rollout_needs_point(rc_rollout_policy_t policy) {
  return policy == RC_ROLLOUT_FEASIBLE || policy == RC_ROLLOUT_BALANCED;
}

static unsigned full_subset(const rc_model_t *m, size_t g) {
  return m->ops->group_radix(m->self, g) - 1u;
}

/* Non-zero when configuration c runs every unit of every group in `mask`. */
static int runs_all_of(const rc_model_t *m, size_t c, unsigned mask) {
  const size_t groups = m->ops->groups(m->self);
  for (size_t g = 0; g < groups; g++) {
    if (((mask >> g) & 1u) && m->ops->group_subset(m->self, c, g) != full_subset(m, g)) {
      return 0;
    }
  }
  return 1;
}

unsigned rc_rollout_safe_all(const rc_model_t *model, const rc_mission_t *mission, size_t step,
                             const uint16_t *allowed, size_t allowed_count) {
  assert(model != NULL && mission != NULL && allowed != NULL);
  const size_t groups = model->ops->groups(model->self);
  unsigned mask = 0;
  for (size_t g = 0; g < groups; g++) {
    for (size_t k = 0; k < allowed_count; k++) {
      if (runs_all_of(model, allowed[k], 1u << g)) {
        if (model->ops->group_safe(model->self, g, allowed[k], mission, step)) {
          mask |= 1u << g;
        }
        break;
      }
    }
  }
  return mask;
}

/* The number of running units of configuration c (popcount of its subsets). */
static unsigned units_running(const rc_model_t *m, size_t c) {
  const size_t groups = m->ops->groups(m->self);
  unsigned n = 0;
  for (size_t g = 0; g < groups; g++) {
    for (unsigned s = m->ops->group_subset(m->self, c, g); s; s &= s - 1u) {
      n++;
    }
  }
  return n;
}

size_t rc_rollout_candidates(const rc_rollout_view_t *v, uint16_t *out) {
  assert(v != NULL && out != NULL);
  size_t count = 0;
  for (size_t k = 0; k < v->allowed_count; k++) {
    if (runs_all_of(v->model, v->allowed[k], v->safe_all)) {
      out[count++] = v->allowed[k];
    }
  }
  return count;
}

/* The first candidate that runs the most units, or -1 when there is none. */
static int balanced_default(const rc_rollout_view_t *v) {
  int best = -1;
  unsigned best_units = 0;
  for (size_t k = 0; k < v->candidate_count; k++) {
    const unsigned n = units_running(v->model, v->candidates[k]);
    if (best < 0 || n > best_units) {
      best = v->candidates[k];
      best_units = n;
    }
  }
  return best;
}

/* The point estimate's verdict on one group under one subset: whether it
 * meets the step and its worst unit wear after it (INFINITY when it does
 * not meet it). A group's verdict depends only on its own subset, so each
 * is computed once per step, not once per configuration. */
typedef struct {
  uint64_t known[RC_MAX_GROUPS][(1u << RC_MAX_GROUP_UNITS) / 64];
  double wear[RC_MAX_GROUPS][1u << RC_MAX_GROUP_UNITS];
} verdicts_t;

static double group_verdict(const rc_rollout_view_t *v, verdicts_t *memo, size_t g, size_t c) {
  const rc_model_t *m = v->model;
  const unsigned s = m->ops->group_subset(m->self, c, g);
  const uint64_t bit = UINT64_C(1) << (s % 64);
  if (!(memo->known[g][s / 64] & bit)) {
    memo->known[g][s / 64] |= bit;
    memo->wear[g][s] = m->ops->point_meets(m->self, v->state, g, c, v->mission, v->step)
                           ? m->ops->point_wear(m->self, v->state, v->param, g, c, v->mission,
                                                v->step)
                           : INFINITY;
  }
  return memo->wear[g][s];
}

/* Worst wear after the step over the groups outside `safe`, or INFINITY when
 * one of them does not meet the step on the point estimate. */
static double unsafe_worst_wear(const rc_rollout_view_t *v, verdicts_t *memo, size_t c) {
  const rc_model_t *m = v->model;
  const size_t groups = m->ops->groups(m->self);
  double worst = 0.0;
  for (size_t g = 0; g < groups; g++) {
    if ((v->safe_all >> g) & 1u) {
      continue;
    }
    const double wear = group_verdict(v, memo, g, c);
    if (wear == INFINITY) {
      return INFINITY;
    }
    worst = wear > worst ? wear : worst;
  }
  return worst;
}

static int balanced_choice(const rc_rollout_view_t *v) {
  verdicts_t memo;
  memset(memo.known, 0, sizeof memo.known);
  int best = -1;
  double best_wear = INFINITY;
  for (size_t k = 0; k < v->candidate_count; k++) {
    const size_t c = v->candidates[k];
    const double wear = unsafe_worst_wear(v, &memo, c);
    if (wear < best_wear) {
      best_wear = wear;
      best = (int)c;
    }
  }
  if (best < 0) {
    best = balanced_default(v);
  }
  return best >= 0 ? best : v->model->ops->fallback(v->model->self, v->step);
}

static int meets_on_point(const rc_rollout_view_t *v, size_t c) {
  const rc_model_t *m = v->model;
  const size_t groups = m->ops->groups(m->self);
  for (size_t g = 0; g < groups; g++) {
    if (!m->ops->point_meets(m->self, v->state, g, c, v->mission, v->step)) {
      return 0;
    }
  }
  return 1;
}

static int feasible_choice(const rc_rollout_view_t *v, rc_rng_t *rng) {
  uint16_t feasible[RC_MAX_CONFIGURATIONS];
  uint32_t count = 0;
  for (size_t k = 0; k < v->allowed_count; k++) {
    if (meets_on_point(v, v->allowed[k])) {
      feasible[count++] = v->allowed[k];
    }
  }
  if (count == 0) {
    return v->model->ops->fallback(v->model->self, v->step);
  }
  return feasible[rc_rng_below(rng, count)];
}

int rc_rollout_choose(rc_rollout_policy_t policy, const rc_rollout_view_t *view, rc_rng_t *rng) {
  assert(view != NULL && view->allowed_count > 0 && rng != NULL);
  switch (policy) {
  case RC_ROLLOUT_UNIFORM:
    return view->allowed[rc_rng_below(rng, (uint32_t)view->allowed_count)];
  case RC_ROLLOUT_FEASIBLE:
    return feasible_choice(view, rng);
  case RC_ROLLOUT_BALANCED:
    return balanced_choice(view);
  case RC_ROLLOUT_STANDARD:
  case RC_ROLLOUT_POLICIES:
    break;
  }
  return view->model->ops->fallback(view->model->self, view->step);
}

unsigned rc_rollout_unneeded_groups(rc_rollout_policy_t policy, const rc_rollout_view_t *views,
                                    size_t count) {
  if (policy != RC_ROLLOUT_BALANCED && policy != RC_ROLLOUT_STANDARD) {
    return 0; /* uniform may choose anything; feasible looks at every group */
  }
  unsigned mask = ~0u;
  for (size_t d = 0; d < count && mask; d++) {
    const rc_rollout_view_t *v = &views[d];
    if (policy == RC_ROLLOUT_BALANCED) {
      /* It runs the safe groups fully whenever it can, and never looks at them. */
      mask &= v->candidate_count > 0 ? v->safe_all : 0u;
    } else {
      const int c = v->model->ops->fallback(v->model->self, v->step);
      unsigned full = 0;
      for (size_t g = 0; c >= 0 && g < v->model->ops->groups(v->model->self); g++) {
        full |= runs_all_of(v->model, (size_t)c, 1u << g) ? 1u << g : 0u;
      }
      mask &= v->safe_all & full;
    }
  }
  return count ? mask : 0u;
}
