/* The objectives' per-step losses (objective.h). With H the steps planned,
 * a plan's losses summed give:
 *   summed risk:        sum_t risk_t (the paper);
 *   mission success:    sum_t first_t = 1 - P(no shortfall);
 *   time to shortfall:  sum_t lost_t / H = 1 - E[steps met before the
 *                       first shortfall] / H;
 *   success then time:  (1 - P(success)) + epsilon * (the same share),
 *                       epsilon small enough that success dominates
 *                       (the proof is in docs/planner.md);
 *   success then steps: (1 - P(success)) + epsilon * (sum_t lost_t +
 *                       sum_t risk_t) / 2H: after success, the steps lost
 *                       from the first shortfall on and the steps short
 *                       weigh alike, so that a plan keeps meeting steps
 *                       once a shortfall is certain (docs/planner.md). */
#include "objective.h"

#include <assert.h>
#include <string.h>

static const char *const names[RC_OBJECTIVES] = {"summed-risk", "mission-success",
                                                 "time-to-shortfall", "success-then-time",
                                                 "success-then-steps"};

rc_status_t rc_objective_parse(const char *name, rc_objective_t *out) {
  if (name == NULL || out == NULL) {
    return RC_E_INVALID_ARG;
  }
  for (int i = 0; i < RC_OBJECTIVES; i++) {
    if (strcmp(name, names[i]) == 0) {
      *out = (rc_objective_t)i;
      return RC_OK;
    }
  }
  return RC_E_NOT_FOUND;
}

const char *rc_objective_name(rc_objective_t objective) {
  return (int)objective >= 0 && (int)objective < RC_OBJECTIVES ? names[objective] : NULL;
}

double rc_objective_epsilon(const rc_particles_t *root) {
  assert(root != NULL);
  double total = 0.0, lightest = 0.0;
  for (size_t i = 0; i < root->count; i++) {
    const double w = root->weight[i];
    total += w;
    lightest = i == 0 || w < lightest ? w : lightest;
  }
  return total > 0.0 ? lightest / total : 0.0;
}

rc_loss_weights_t rc_objective_weights(rc_objective_t objective, const rc_particles_t *root,
                                       size_t horizon) {
  assert(root != NULL);
  const double per_step = horizon > 0 ? 1.0 / (double)horizon : 0.0;
  switch (objective) {
  case RC_OBJECTIVE_MISSION_SUCCESS:
    return (rc_loss_weights_t){.first = 1.0};
  case RC_OBJECTIVE_TIME_TO_SHORTFALL:
    return (rc_loss_weights_t){.lost = per_step};
  case RC_OBJECTIVE_SUCCESS_THEN_TIME:
    return (rc_loss_weights_t){.first = 1.0, .lost = rc_objective_epsilon(root) * per_step};
  case RC_OBJECTIVE_SUCCESS_THEN_STEPS: {
    const double half = 0.5 * rc_objective_epsilon(root) * per_step;
    return (rc_loss_weights_t){.first = 1.0, .lost = half, .risk = half};
  }
  case RC_OBJECTIVE_SUMMED_RISK:
  default:
    return (rc_loss_weights_t){.risk = 1.0};
  }
}
