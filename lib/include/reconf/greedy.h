/* The greedy baseline: each step, the configuration with the least step
 * risk, ties broken by the least added degradation. */
#ifndef RECONF_GREEDY_H
#define RECONF_GREEDY_H

#include "reconf/particles.h"
#include "reconf/propulsion.h"
#include "reconf/status.h"

/* Added degradation of a step, the greedy's tie-break measure: the summed
 * increase over the four units of the weighted mean degradation, each
 * normalised by its failure level (A_L,max for leak area, the failure
 * eccentricity for motors). `before` and `after` hold the same particles. */
double rc_greedy_added_degradation(const rc_propulsion_params_t *params,
                                   const rc_particles_t *before, const rc_particles_t *after);

/* Try all 9 configurations on `set` for one step and return in *chosen the
 * one with the least risk at the end of the step; among those within 1e-12
 * of it, the least added degradation; then the lowest index. `scratch` must
 * hold set->count particles. *risk (if not NULL) gets the chosen risk. */
rc_status_t rc_greedy_choose(rc_propulsion_t *prop, const rc_particles_t *set,
                             const rc_demand_t *demand, rc_particles_t *scratch,
                             rc_configuration_t *chosen, double *risk);

#endif
