/* Rollout policies: how the planner chooses configurations after the tree.
 * They see the system only through the model interface (model.h) and a
 * point estimate (the rollout set's weighted mean state and parameters). */
#ifndef RECONF_ROLLOUT_H
#define RECONF_ROLLOUT_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/mission.h"
#include "reconf/model.h"
#include "reconf/rng.h"
#include "reconf/status.h"

typedef enum {
  RC_ROLLOUT_UNIFORM,  /* uniform over the step's allowed configurations */
  RC_ROLLOUT_FEASIBLE, /* uniform over those whose groups all meet the step on the mean */
  RC_ROLLOUT_STANDARD, /* the model's fallback (the all-units configuration when allowed) */
  RC_ROLLOUT_BALANCED, /* groups that cannot fall short run all their units; among the
                          allowed configurations that do that and meet the step on the
                          mean, the one whose other groups' worst wear after the step is
                          least (it spreads wear over redundant units) */
  RC_ROLLOUT_POLICIES  /* count, not a policy */
} rc_rollout_policy_t;

/* Parse a policy name ("uniform", "feasible", "standard", "balanced"). */
rc_status_t rc_rollout_policy_parse(const char *name, rc_rollout_policy_t *out);
const char *rc_rollout_policy_name(rc_rollout_policy_t policy);

/* What a policy may look at for one step. `allowed` lists the step's
 * allowed configurations (count > 0); `safe_all` has bit g set when group g
 * cannot fall short at this step when all its units run (rc_rollout_safe_all);
 * `state` and `param` are the point estimate, indexed by dimension (NULL
 * for policies that do not look, see rc_rollout_needs_point). */
typedef struct {
  const rc_model_t *model;
  const rc_mission_t *mission;
  size_t step;
  const uint16_t *allowed;
  size_t allowed_count;
  unsigned safe_all;
  /* The allowed configurations that run every unit of the safe_all groups
   * (rc_rollout_candidates), for the balanced policy. */
  const uint16_t *candidates;
  size_t candidate_count;
  const double *state;
  const double *param;
} rc_rollout_view_t;

/* The candidates of a view (its allowed configurations that run every unit
 * of its safe_all groups) into `out` (room for allowed_count); returns how
 * many. Done once per step and search, not per rollout. */
size_t rc_rollout_candidates(const rc_rollout_view_t *view, uint16_t *out);

/* The safe_all mask of a step: groups that cannot fall short there with all
 * their units running, in a configuration allowed at the step. */
unsigned rc_rollout_safe_all(const rc_model_t *model, const rc_mission_t *mission, size_t step,
                             const uint16_t *allowed, size_t allowed_count);

/* Non-zero when `policy` needs the point estimate. */
int rc_rollout_needs_point(rc_rollout_policy_t policy);

/* Groups (bit mask) that `policy` needs no states of on the steps `views`
 * (one per remaining step, point estimate unused): its choices never look
 * at them, and they cannot fall short under what it chooses, so a rollout
 * need neither step nor score them. */
unsigned rc_rollout_unneeded_groups(rc_rollout_policy_t policy, const rc_rollout_view_t *views,
                                    size_t count);

/* The configuration `policy` chooses for the step; draws from `rng` only for
 * the random policies. */
int rc_rollout_choose(rc_rollout_policy_t policy, const rc_rollout_view_t *view, rc_rng_t *rng);

#endif
