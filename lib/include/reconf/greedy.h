/* The greedy baseline: each step, the allowed configuration with the least
 * step risk, ties broken by the least added degradation. Works on any
 * system (system.h). */
#ifndef RECONF_GREEDY_H
#define RECONF_GREEDY_H

#include <stddef.h>

#include "reconf/mission.h"
#include "reconf/particles.h"
#include "reconf/powerchain.h"
#include "reconf/status.h"
#include "reconf/system.h"

/* Added degradation of a step, the greedy's tie-break measure: the sum over
 * all units of the system, in unit order, of the increase of the unit's
 * weighted mean state divided by its failure level (A_L,max of that unit for
 * a leak area, its failure eccentricity for a motor: the scale of
 * rc_powerchain_unit_wear). `before` and `after` hold the same particles. */
double rc_greedy_added_degradation(const rc_system_t *sys, const rc_particles_t *before,
                                   const rc_particles_t *after);

/* Try every configuration allowed at mission step `step` (0-based;
 * rc_system_allowed_list of the workspace's system) on `set` for one step
 * and return in *chosen the index of the one with the least risk at the end
 * of the step; among those within 1e-12 of it, the least added degradation;
 * then the lowest index. `scratch` must hold set->count particles. *risk (if
 * not NULL) gets the chosen risk. When the step allows no configuration,
 * *chosen is -1 and *risk 1 (RC_OK). Errors: RC_E_INVALID_ARG for NULL
 * arguments, the transition's errors otherwise. */
rc_status_t rc_greedy_choose(rc_powerchain_t *pc, const rc_particles_t *set,
                             const rc_demand_t *demand, size_t step, rc_particles_t *scratch,
                             int *chosen, double *risk);

/* rc_greedy_choose among the configurations the system's reconfiguration
 * constraints admit after `history` (constraints.h); NULL or a system
 * without constraints: rc_greedy_choose. */
rc_status_t rc_greedy_choose_admitted(rc_powerchain_t *pc, const rc_particles_t *set,
                                      const rc_demand_t *demand, size_t step,
                                      const rc_history_t *history, rc_particles_t *scratch,
                                      int *chosen, double *risk);

#endif
