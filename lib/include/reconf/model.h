/* The planner's view of a system model: a small table of functions that the
 * planner calls and never looks behind (see docs/planner.md, "The model
 * boundary"). A model instance works on particle sets of one size; the
 * planner is given one for the tree (all particles) and one for rollouts.
 *
 * What the planner relies on:
 * - configurations are numbered 0 .. configurations-1; each step allows a
 *   subset of them;
 * - the states are grouped, and a group's states after a sequence of steps
 *   depend only on that group's own subsets along the sequence (its history,
 *   named by a key built from `group_subset` digits in base `group_radix`);
 * - a step's loss is the weighted fraction of particles short, and a group
 *   may be known, before any state is computed, to be unable to fall short
 *   at a step whatever its degradation (`group_safe`): then its states need
 *   not be computed for scoring that step. */
#ifndef RECONF_MODEL_H
#define RECONF_MODEL_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/constraints.h"
#include "reconf/mission.h"
#include "reconf/particles.h"
#include "reconf/status.h"

typedef struct {
  /* Configurations in all, and the default for rollouts and fallbacks at a
   * step (an allowed one, or -1 when the step allows none). */
  size_t (*configurations)(const void *self);
  int (*fallback)(const void *self, size_t step);
  /* The configurations allowed at `step`, in increasing order, into `out`
   * (room for configurations()); returns how many. */
  size_t (*allowed)(const void *self, size_t step, uint16_t *out);
  /* Groups, each group's state dimensions (first and count, contiguous), the
   * subset digit a configuration puts in a group's history and its radix
   * (digits are < radix). */
  size_t (*groups)(const void *self);
  size_t (*group_states)(const void *self, size_t group, size_t *first_dim);
  unsigned (*group_subset)(const void *self, size_t config, size_t group);
  unsigned (*group_radix)(const void *self, size_t group);
  /* Step the states of one group of every particle of `set` in place, under
   * configuration `config` at mission step `step`. */
  rc_status_t (*step_group)(void *self, rc_particles_t *set, size_t group, size_t config,
                            const rc_mission_t *mission, size_t step);
  /* Non-zero when `root`'s states lie where group_safe's bound holds. */
  int (*bound_holds)(const void *self, const rc_particles_t *root);
  /* Non-zero when group `group` cannot fall short under `config` at `step`
   * even at its worst reachable degradation. */
  int (*group_safe)(const void *self, size_t group, size_t config, const rc_mission_t *mission,
                    size_t step);
  /* Set is_short[i] for every particle of `set` (states at the end of the
   * step) short in one of the groups in `group_mask` (bit g: group g) under
   * `config` at `step`; entries of particles not short are left alone. */
  void (*mark_short)(const void *self, const rc_particles_t *set, size_t config,
                     const rc_mission_t *mission, size_t step, unsigned group_mask,
                     unsigned char *is_short);
  /* For rollout policies, on a point estimate (`state` and `param` indexed by
   * dimension): non-zero when group `group` meets `step` under `config`, and
   * the worst wear (0 new .. 1 failed) among its units after the step. */
  int (*point_meets)(const void *self, const double *state, size_t group, size_t config,
                     const rc_mission_t *mission, size_t step);
  double (*point_wear)(const void *self, const double *state, const double *param, size_t group,
                       size_t config, const rc_mission_t *mission, size_t step);
  /* The wear (0 new .. 1 failed) a value of state dimension `dim` means,
   * linear in the state: the scale on which degradation of different units
   * is compared (the greedy first plan's tie-break). */
  double (*state_wear)(const void *self, size_t dim, double value);
  /* The reconfiguration constraints (constraints.h) every sequence must keep
   * to, or NULL when none is set (then what a step allows depends only on
   * the step). May itself be NULL. */
  const rc_constraints_t *(*constraints)(const void *self);
} rc_model_ops_t;

typedef struct {
  const rc_model_ops_t *ops;
  void *self;
  size_t particles; /* the set size this instance works on */
  size_t state_dim; /* dimensions of the sets it works on */
  size_t param_dim;
} rc_model_t;

/* Makes model instances: a search on several threads needs its own per
 * thread (an instance holds its workspaces), and the caller, who knows the
 * model, says how they are made. `open` makes one for sets of `particles`
 * particles, for the tree (rollout 0) or for rollouts (1), into *out, and
 * returns non-zero on success; `close` frees one it made. Rollouts use the
 * tree's instance when their particle count is the tree's, unless
 * `rollout_differs` (a cheaper integrator for rollouts, say). */
typedef struct {
  int (*open)(void *ctx, size_t particles, int rollout, rc_model_t *out);
  void (*close)(void *ctx, rc_model_t *model);
  void (*release)(void *ctx); /* when the user is done with the factory; may be NULL */
  void *ctx;
  int rollout_differs;
} rc_model_factory_t;

#endif
