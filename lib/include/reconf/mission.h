/* The mission: required speed per step and what each step asks of the
 * propulsion system (section 4.1; the reference scenario's speed list). */
#ifndef RECONF_MISSION_H
#define RECONF_MISSION_H

#include <stddef.h>

#include "reconf/propulsion.h"
#include "reconf/status.h"
#include "reconf/vessel.h"

#define RC_MAX_STEPS 64

typedef struct {
  size_t steps;
  double speed_mps[RC_MAX_STEPS];
  rc_demand_t demand[RC_MAX_STEPS]; /* P_m,t from Eq. 15, D_t from the electrical chain */
} rc_mission_t;

/* Build a mission of `steps` (1..RC_MAX_STEPS) steps from the required
 * speeds (finite, >= 0), converting each to power with the vessel model.
 * RC_E_INVALID_ARG for bad arguments, RC_E_CAPACITY for too many steps. On
 * failure *mission is unchanged. */
rc_status_t rc_mission_build(rc_mission_t *mission, const rc_vessel_params_t *vessel,
                             const rc_propulsion_params_t *propulsion, const double *speed_mps,
                             size_t steps);

#endif
