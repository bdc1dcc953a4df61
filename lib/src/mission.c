#include "reconf/mission.h"

#include "reconf/powerchain.h"

#include <assert.h>
#include <math.h>

rc_status_t rc_mission_build(rc_mission_t *mission, const rc_vessel_params_t *vessel,
                             const rc_system_t *sys, const double *speed_mps, size_t steps) {
  if (mission == NULL || vessel == NULL || sys == NULL || speed_mps == NULL ||
      steps == 0) {
    return RC_E_INVALID_ARG;
  }
  if (steps > RC_MAX_STEPS) {
    return RC_E_CAPACITY;
  }
  rc_mission_t built = {.steps = steps};
  for (size_t t = 0; t < steps; t++) {
    if (!(speed_mps[t] >= 0.0 && speed_mps[t] <= RC_MAX_SPEED_MPS)) {
      return RC_E_INVALID_ARG;
    }
    rc_vessel_operating_point_t op;
    rc_status_t st = rc_vessel_operating_point(vessel, speed_mps[t], &op);
    if (st != RC_OK) {
      return st;
    }
    built.speed_mps[t] = speed_mps[t];
    built.demand[t] = rc_powerchain_demand(sys, op.power_kw);
  }
  assert(built.steps == steps);
  *mission = built;
  return RC_OK;
}
