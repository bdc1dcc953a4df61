/* The mission (mission.h): each step's mean speed converted to power with
 * the vessel model (Eq. 15) and to D_t with the electrical chain, and the
 * optional speed standard deviations and sea states of uncertain demand. The vessel's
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

/* The largest speed factor of the mission's sea states (1 with none). */
static double max_sea_factor(const rc_mission_t *mission) {
  double most = mission->sea_states > 0 ? 0.0 : 1.0;
  for (size_t k = 0; k < mission->sea_states; k++) {
    most = fmax(most, mission->sea_factor[k]);
  }
  return most;
}

/* demand_bound[t], and demand_max[t] until the draws are keyed: the demand
 * at the fastest speed any draw can give (exactly the mean's when known). */
static void set_bound(rc_mission_t *mission, size_t t) {
  if (!rc_mission_step_uncertain(mission, t)) {
    mission->demand_bound[t] = mission->demand[t];
  } else {
    const double top = max_sea_factor(mission) *
                       (mission->speed_mps[t] + RC_DEMAND_Z_MAX * mission->speed_sd_mps[t]);
    mission->demand_bound[t] = rc_mission_demand_at(mission, fmin(top, RC_MAX_SPEED_MPS));
  }
  mission->demand_max[t] = mission->demand_bound[t];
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
    set_bound(mission, t);
  }
  mission->drawn_particles = 0; /* the draws must be keyed again */
  return RC_OK;
}

rc_status_t rc_mission_set_sea_states(rc_mission_t *mission, const double *weights,
                                      const double *factors, size_t count) {
  if (mission == NULL || count > RC_MAX_SEA_STATES ||
      (count > 0 && (weights == NULL || factors == NULL)) || !(mission->efficiency > 0.0)) {
    return RC_E_INVALID_ARG;
  }
  double total = 0.0;
  for (size_t k = 0; k < count; k++) {
    if (!(weights[k] > 0.0 && weights[k] <= RC_SEA_WEIGHT_MAX && factors[k] > 0.0 &&
          factors[k] <= RC_SEA_FACTOR_MAX)) {
      return RC_E_INVALID_ARG;
    }
    total += weights[k];
  }
  double below = 0.0;
  for (size_t k = 0; k < count; k++) {
    mission->sea_weight[k] = weights[k];
    mission->sea_factor[k] = factors[k];
    below += weights[k];
    mission->sea_cdf[k] = k + 1 == count ? 1.0 : below / total; /* no rounding gap at 1 */
  }
  mission->sea_states = count;
  for (size_t t = 0; t < mission->steps; t++) {
    set_bound(mission, t);
  }
  mission->drawn_particles = 0;
  return RC_OK;
}

int rc_mission_step_uncertain(const rc_mission_t *mission, size_t step) {
  assert(mission != NULL && step < RC_MAX_STEPS);
  return mission->speed_sd_mps[step] > 0.0 || mission->sea_states > 0;
}

int rc_mission_uncertain(const rc_mission_t *mission, size_t step) {
  assert(mission != NULL);
  for (size_t t = step; t < mission->steps; t++) {
    if (rc_mission_step_uncertain(mission, t)) {
      return 1;
    }
  }
  return 0;
}

size_t rc_mission_sea_state_of(const rc_mission_t *mission, double u) {
  assert(mission != NULL);
  size_t k = 0;
  while (k + 1 < mission->sea_states && !(u < mission->sea_cdf[k])) {
    k++;
  }
  return k;
}

double rc_mission_mean_sea_factor(const rc_mission_t *mission) {
  assert(mission != NULL);
  if (mission->sea_states == 0) {
    return 1.0;
  }
  double total = 0.0, weighted = 0.0;
  for (size_t k = 0; k < mission->sea_states; k++) {
    total += mission->sea_weight[k];
    weighted += mission->sea_weight[k] * mission->sea_factor[k];
  }
  return weighted / total;
}

void rc_mission_mean(rc_mission_t *out, const rc_mission_t *mission) {
  assert(out != NULL && mission != NULL);
  *out = *mission;
  const double factor = rc_mission_mean_sea_factor(mission);
  for (size_t t = 0; t < out->steps; t++) {
    if (mission->sea_states > 0) { /* the mean state's speed: see docs/demand.md */
      out->speed_mps[t] = fmin(factor * mission->speed_mps[t], RC_MAX_SPEED_MPS);
      out->demand[t] = rc_mission_demand_at(mission, out->speed_mps[t]);
    }
    out->speed_sd_mps[t] = 0.0;
    out->demand_bound[t] = out->demand[t];
    out->demand_max[t] = out->demand[t];
  }
  out->sea_states = 0;
  out->drawn_particles = 0;
}

void rc_mission_draw(rc_mission_t *mission, uint64_t seed, size_t particles) {
  assert(mission != NULL);
  mission->demand_seed = seed;
  mission->drawn_particles = particles;
  for (size_t t = 0; t < mission->steps; t++) {
    if (!rc_mission_step_uncertain(mission, t)) {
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
