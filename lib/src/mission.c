/* The mission (mission.h): each step's mean speed converted to power with
 * the vessel model (Eq. 15) and to D_t with the electrical chain, and the
 * optional speed standard deviations of uncertain demand. The vessel's
 * power is exactly cubic in the speed (resistance grows with U^2 and the
 * propeller's rate with U, so the advance ratio is constant), so one
 * coefficient k = P(1 m/s) gives a drawn speed's power without the vessel. */
#include "reconf/mission.h"

#include "reconf/demand.h"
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
  rc_mission_t built = {.steps = steps,
                        .efficiency = sys->electrical.efficiency,
                        .hotel_load_kw = sys->electrical.hotel_load_kw};
  rc_vessel_operating_point_t unit;
  rc_status_t st = rc_vessel_operating_point(vessel, 1.0, &unit);
  if (st != RC_OK) {
    return st;
  }
  built.power_per_speed3_kw = unit.power_kw;
  for (size_t t = 0; t < steps; t++) {
    if (!(speed_mps[t] >= 0.0 && speed_mps[t] <= RC_MAX_SPEED_MPS)) {
      return RC_E_INVALID_ARG;
    }
    rc_vessel_operating_point_t op;
    st = rc_vessel_operating_point(vessel, speed_mps[t], &op);
    if (st != RC_OK) {
      return st;
    }
    built.speed_mps[t] = speed_mps[t];
    built.demand[t] = rc_powerchain_demand(sys, op.power_kw);
    built.demand_bound[t] = built.demand[t];
    built.demand_max[t] = built.demand[t];
  }
  assert(built.steps == steps);
  *mission = built;
  return RC_OK;
}

rc_demand_t rc_mission_demand_at(const rc_mission_t *mission, double speed_mps) {
  assert(mission != NULL && speed_mps >= 0.0 && mission->efficiency > 0.0);
  const double p_kw = mission->power_per_speed3_kw * speed_mps * speed_mps * speed_mps;
  return (rc_demand_t){.motor_power_kw = p_kw,
                       .electrical_demand_kw = p_kw / mission->efficiency + mission->hotel_load_kw};
}

rc_status_t rc_mission_set_speed_sd(rc_mission_t *mission, const double *sd_mps, size_t steps) {
  if (mission == NULL || sd_mps == NULL || steps > mission->steps ||
      !(mission->efficiency > 0.0)) {
    return RC_E_INVALID_ARG;
  }
  for (size_t t = 0; t < steps; t++) {
    if (!(sd_mps[t] >= 0.0 && sd_mps[t] <= RC_MAX_SPEED_MPS)) {
      return RC_E_INVALID_ARG;
    }
  }
  for (size_t t = 0; t < steps; t++) {
    mission->speed_sd_mps[t] = sd_mps[t];
    if (sd_mps[t] == 0.0) {
      mission->demand_bound[t] = mission->demand[t]; /* exactly the mean's */
    } else {
      const double top = mission->speed_mps[t] + RC_DEMAND_Z_MAX * sd_mps[t];
      mission->demand_bound[t] = rc_mission_demand_at(mission, fmin(top, RC_MAX_SPEED_MPS));
    }
    mission->demand_max[t] = mission->demand_bound[t];
  }
  mission->drawn_particles = 0; /* the draws must be keyed again */
  return RC_OK;
}

int rc_mission_uncertain(const rc_mission_t *mission, size_t step) {
  assert(mission != NULL);
  for (size_t t = step; t < mission->steps; t++) {
    if (mission->speed_sd_mps[t] > 0.0) {
      return 1;
    }
  }
  return 0;
}

void rc_mission_mean(rc_mission_t *out, const rc_mission_t *mission) {
  assert(out != NULL && mission != NULL);
  *out = *mission;
  for (size_t t = 0; t < out->steps; t++) {
    out->speed_sd_mps[t] = 0.0;
    out->demand_bound[t] = out->demand[t];
    out->demand_max[t] = out->demand[t];
  }
  out->drawn_particles = 0;
}

void rc_mission_draw(rc_mission_t *mission, uint64_t seed, size_t particles) {
  assert(mission != NULL);
  mission->demand_seed = seed;
  mission->drawn_particles = particles;
  for (size_t t = 0; t < mission->steps; t++) {
    if (mission->speed_sd_mps[t] == 0.0) {
      mission->demand_max[t] = mission->demand[t];
      continue;
    }
    double fastest = 0.0; /* the power law is increasing: the fastest draw is the largest */
    for (size_t i = 0; i < particles; i++) {
      fastest = fmax(fastest, rc_demand_speed(mission, i, t));
    }
    mission->demand_max[t] = rc_mission_demand_at(mission, fastest);
  }
}

const rc_demand_t *rc_mission_demand_max(const rc_mission_t *mission, size_t particles,
                                         size_t step) {
  assert(mission != NULL && step < mission->steps);
  return particles <= mission->drawn_particles ? &mission->demand_max[step]
                                               : &mission->demand_bound[step];
}
