/* The power chain: every group supplies its stage's demand (mission.h's
 * rc_chain_demand: in the reference, groups of the electrical stage supply
 * D_t = P / eta + hotel, groups of the shaft stage deliver the propulsion
 * power P); the running units of a group that have not failed share its demand in
 * proportion to their rating. What a unit delivers, how it wears and fails
 * is its kind's (kind.h). Transition T(s, a, m; theta) over a whole
 * particle set (Eqs. 7-8), shortfall and risk (Eqs. 3, 9), and the bounds
 * and point estimates behind the planner's model interface (model.h). */
#ifndef RECONF_POWERCHAIN_H
#define RECONF_POWERCHAIN_H

#include <stddef.h>

#include "reconf/mission.h"
#include "reconf/model.h"
#include "reconf/particles.h"
#include "reconf/status.h"
#include "reconf/system.h"

/* What a group must deliver at a step: its stage's demand (in the
 * reference D_t for the electrical stage, P for the shaft), in the stage's
 * unit. */
double rc_powerchain_group_demand(const rc_system_t *sys, size_t group,
                                     const rc_demand_t *demand);

/* What group `group` can carry (in its stage's unit) with units `subset` running at the
 * states of particle `i` of `set`: its running units' capacities (their
 * kind's), summed in unit order. A particle is short in the group when
 * this is below the group's demand. */
double rc_powerchain_group_capacity(const rc_system_t *sys, const rc_particles_t *set, size_t i,
                                       size_t group, unsigned subset);

/* Non-zero when particle `i` of `set` (end-of-step states) is short in group
 * `group` with units `subset` running: their summed capacity below the
 * group's demand. */
int rc_powerchain_group_short(const rc_system_t *sys, const rc_particles_t *set, size_t i,
                              size_t group, unsigned subset, const rc_demand_t *demand);

/* Non-zero when particle `i` is short in some group under configuration `c`. */
int rc_powerchain_is_short(const rc_system_t *sys, const rc_particles_t *set, size_t i, size_t c,
                           const rc_demand_t *demand);

/* Non-zero when group `group` with `subset` running meets `demand` even at
 * its worst reachable degradation: the summed worst capacities of its
 * running units (their kind's; for a boost leak every leak at A_L,max,
 * which holds while no leak starts above it; for motors every motor
 * failed, so only a zero demand). */
int rc_powerchain_group_always_meets(const rc_system_t *sys, size_t group, unsigned subset,
                                     const rc_demand_t *demand);

/* Non-zero when some configuration allowed at `step` meets `demand` with
 * every unit new (its kind's new capacity): otherwise every particle is
 * short at that step whatever the plan (risk 1). */
int rc_powerchain_step_can_be_met(const rc_system_t *sys, size_t step, const rc_demand_t *demand);

/* Step risk: weighted fraction of particles short under `c` (Eq. 9 with the
 * mean as point estimate); reward is its negative. 0 for an empty set. */
double rc_powerchain_risk(const rc_system_t *sys, const rc_particles_t *set, size_t c,
                          const rc_demand_t *demand);

/* Wear of unit `unit` in state x (its state dimensions), 0 new to 1
 * failed (kind.h: leak area over A_L,max, eccentricity over the failure
 * eccentricity). */
double rc_powerchain_unit_wear(const rc_system_t *sys, size_t unit, const double *x);

/* Opaque transition workspace: each group's kind workspace (a boost leak
 * group's CVODE integrator) for one particle count and the scratch vectors
 * the chain needs, all allocated at create. */
typedef struct rc_powerchain rc_powerchain_t;

/* Create a workspace for sets of exactly `particle_count` particles of
 * `sys` (copied). NULL on allocation or solver set-up failure. */
rc_powerchain_t *rc_powerchain_create(const rc_system_t *sys, size_t particle_count);

void rc_powerchain_destroy(rc_powerchain_t *pc);

/* How many particle demands the workspace has drawn at uncertain steps
 * since it was created (demand.h): it keeps each step's draws under their
 * key and draws a step again only when its key changes (a new plan's
 * demand_seed, another mission), so this counts draws, not their uses. */
uint64_t rc_powerchain_draws(const rc_powerchain_t *pc);

/* Which integrator the kinds use (those with a choice: the boost leak). */
typedef enum {
  RC_INTEGRATOR_CVODE, /* each kind's exact one: for the leak ODE adaptive CVODE (default) */
  RC_INTEGRATOR_RK4,   /* a fixed-step one (Runge-Kutta), for cheap rollouts */
} rc_integrator_kind_t;

/* Switch the workspace's integrator; `rk4_substeps` >= 1 is used by RK4. */
rc_status_t rc_powerchain_set_integrator(rc_powerchain_t *pc, rc_integrator_kind_t kind,
                                         unsigned rk4_substeps);

size_t rc_powerchain_particle_count(const rc_powerchain_t *pc);

/* The system the workspace was created with. */
const rc_system_t *rc_powerchain_system(const rc_powerchain_t *pc);

/* The system's reconfiguration constraints (constraints.h), NULL when it
 * sets none. Owned by pc. */
const rc_constraints_t *rc_powerchain_constraints(const rc_powerchain_t *pc);

/* One step of every particle under configuration `c` and `demand`: Eq. 7
 * for the states (each group's kind steps its units over all particles:
 * the leak ODE by CVODE as one vector, Eq. 17 for the motors), Eq. 8 for
 * the parameters (copied unchanged). `in` and `out` may be the same set. RC_E_INVALID_ARG
 * for a bad configuration or demand, RC_E_SIZE_MISMATCH if in->count is not
 * the workspace's count or `out` is too small, RC_E_SOLVER if a kind's integrator fails
 * (out is then unchanged unless out == in, in which case its states are
 * unchanged too). */
rc_status_t rc_powerchain_transition(rc_powerchain_t *pc, const rc_particles_t *in,
                                     rc_particles_t *out, size_t c, const rc_demand_t *demand);

/* Uncertain demand (demand.h): rc_powerchain_transition at step `step` of
 * `mission` with each particle's own drawn demand (keyed by the mission's
 * demand_seed and the particle's index in `in`); at a step whose speed is
 * known, exactly rc_powerchain_transition with mission->demand[step].
 * Errors as rc_powerchain_transition, RC_E_INVALID_ARG for a step outside
 * the mission. */
rc_status_t rc_powerchain_transition_drawn(rc_powerchain_t *pc, const rc_particles_t *in,
                                           rc_particles_t *out, size_t c,
                                           const rc_mission_t *mission, size_t step);

/* rc_powerchain_is_short and rc_powerchain_risk with each particle's own
 * drawn demand at `step` (the same draws as the transition's): what the
 * planner scores. */
int rc_powerchain_is_short_drawn(const rc_system_t *sys, const rc_particles_t *set, size_t i,
                                 size_t c, const rc_mission_t *mission, size_t step);
double rc_powerchain_risk_drawn(const rc_system_t *sys, const rc_particles_t *set, size_t c,
                                const rc_mission_t *mission, size_t step);

/* One group's half of a transition, in place, with units `subset` running:
 * exactly the states rc_powerchain_transition would give that group. On
 * error `set` is unchanged. */
rc_status_t rc_powerchain_step_group(rc_powerchain_t *pc, rc_particles_t *set, size_t group,
                                     unsigned subset, const rc_demand_t *demand);

/* The planner's view of this workspace (model.h); valid while it lives. */
rc_model_t rc_powerchain_model(rc_powerchain_t *pc);

#endif
