/* The mission: required speed per step and what each step asks of the
 * power chain (section 4.1; the reference scenario's speed list). */
#ifndef RECONF_MISSION_H
#define RECONF_MISSION_H

#include <stddef.h>

#include "reconf/status.h"
#include "reconf/system.h"
#include "reconf/vessel.h"

/* The fastest speed a mission step may ask for, m/s (about 97 knots: far
 * beyond any surface vessel; faster is an input error, not a plan). */
#define RC_MAX_SPEED_MPS 50.0

/* What one mission step asks of the system. */
typedef struct {
  double motor_power_kw;       /* P from Eq. 15: the motor groups must deliver this */
  double electrical_demand_kw; /* D_t = P / eta + hotel: the generator groups supply this */
} rc_demand_t;

typedef struct {
  size_t steps;
  double speed_mps[RC_MAX_STEPS];
  rc_demand_t demand[RC_MAX_STEPS];
} rc_mission_t;

/* Build a mission of `steps` (1..RC_MAX_STEPS) steps from the required
 * speeds (finite, >= 0), converting each to power with the vessel model and
 * to D_t with the system's electrical chain. RC_E_INVALID_ARG for bad
 * arguments, RC_E_CAPACITY for too many steps. On failure *mission is
 * unchanged. */
rc_status_t rc_mission_build(rc_mission_t *mission, const rc_vessel_params_t *vessel,
                             const rc_system_t *sys, const double *speed_mps, size_t steps);

#endif
