/* The mission (mission.h): each step's value (a mean speed converted to
 * power with the vessel model, Eq. 15, or stage 0's demand itself) taken
 * through the chain to every stage's demand, and the optional standard
 * deviations and sea states of uncertain demand. The vessel's power is
 * exactly cubic in the speed (resistance grows with U^2 and the
 * propeller's rate with U, so the advance ratio is constant), so one
 * coefficient k = P(1 m/s) gives a drawn speed's power without the vessel. */
#include "reconf/mission.h"

#include "reconf/demand.h"
#include "reconf/powerchain.h"

#include <assert.h>
#include <math.h>

/* The chain's one formula (mission.h): D_0 = last + load_0, D_k = D_(k-1)
 * / efficiency_k + load_k. */
static rc_demand_t chain_demand(double last, size_t stages, const double *efficiency,
                                const double *load) {
  rc_demand_t d = {{0.0}};
  d.stage[0] = last + load[0];
  for (size_t k = 1; k < stages; k++) {
    d.stage[k] = d.stage[k - 1] / efficiency[k] + load[k];
  }
  return d;
}

rc_demand_t rc_chain_demand(const rc_system_t *sys, double last) {
  assert(sys != NULL && sys->stages >= 1 && sys->stages <= RC_MAX_STAGES);
  /* Zeroed so that an optimiser that cannot see stages >= 1 (the assert is
   * gone under NDEBUG) has nothing uninitialised to warn about. */
  double efficiency[RC_MAX_STAGES] = {0.0}, load[RC_MAX_STAGES] = {0.0};
  for (size_t k = 0; k < sys->stages; k++) {
    efficiency[k] = sys->stage[k].efficiency;
    load[k] = sys->stage[k].load;
  }
  return chain_demand(last, sys->stages, efficiency, load);
}

/* A mission of `steps` steps of the given form with the system's chain,
 * no step yet. */
static rc_status_t start(rc_mission_t *built, const rc_system_t *sys, size_t steps,
                         rc_mission_form_t form) {
  if (steps > RC_MAX_STEPS) {
    return RC_E_CAPACITY;
  }
  if (sys->stages == 0 || sys->stages > RC_MAX_STAGES) {
    return RC_E_INVALID_ARG;
  }
  *built = (rc_mission_t){.steps = steps,
                          .form = form,
                          .value_coeff = 1.0,
                          .value_max = form == RC_MISSION_SPEEDS ? RC_MAX_SPEED_MPS : RC_MAX_DEMAND,
                          .stages = sys->stages};
  for (size_t k = 0; k < sys->stages; k++) {
    if (!(sys->stage[k].efficiency > 0.0)) {
      return RC_E_INVALID_ARG;
    }
    built->stage_efficiency[k] = sys->stage[k].efficiency;
    built->stage_load[k] = sys->stage[k].load;
  }
  return RC_OK;
}

/* Step t's value x, its demand (`demand`: stage 0's, from the vessel model
 * or given), and the bounds that equal it while the step is known. */
static void set_step(rc_mission_t *built, const rc_system_t *sys, size_t t, double value,
                     double demand) {
  built->speed_mps[t] = value;
  built->demand[t] = rc_chain_demand(sys, demand);
  built->demand_bound[t] = built->demand[t];
  built->demand_max[t] = built->demand[t];
}

rc_status_t rc_mission_build(rc_mission_t *mission, const rc_vessel_params_t *vessel,
                             const rc_system_t *sys, const double *speed_mps, size_t steps) {
  if (mission == NULL || vessel == NULL || sys == NULL || speed_mps == NULL ||
      steps == 0) {
    return RC_E_INVALID_ARG;
  }
  rc_mission_t built;
  rc_status_t st = start(&built, sys, steps, RC_MISSION_SPEEDS);
  if (st != RC_OK) {
    return st;
  }
  rc_vessel_operating_point_t unit;
  st = rc_vessel_operating_point(vessel, 1.0, &unit);
  if (st != RC_OK) {
    return st;
  }
  built.value_coeff = unit.power_kw;
  for (size_t t = 0; t < steps; t++) {
    if (!(speed_mps[t] >= 0.0 && speed_mps[t] <= RC_MAX_SPEED_MPS)) {
      return RC_E_INVALID_ARG;
    }
    rc_vessel_operating_point_t op;
    st = rc_vessel_operating_point(vessel, speed_mps[t], &op);
    if (st != RC_OK) {
      return st;
    }
    set_step(&built, sys, t, speed_mps[t], op.power_kw);
  }
  *mission = built;
  return RC_OK;
}

rc_status_t rc_mission_build_demands(rc_mission_t *mission, const rc_system_t *sys,
                                     const double *demand, size_t steps) {
  if (mission == NULL || sys == NULL || demand == NULL || steps == 0) {
    return RC_E_INVALID_ARG;
  }
  rc_mission_t built;
  rc_status_t st = start(&built, sys, steps, RC_MISSION_DEMANDS);
  if (st != RC_OK) {
    return st;
  }
  for (size_t t = 0; t < steps; t++) {
    if (!(demand[t] >= 0.0 && demand[t] <= RC_MAX_DEMAND)) {
      return RC_E_INVALID_ARG;
    }
    set_step(&built, sys, t, demand[t], demand[t]);
  }
  *mission = built;
  return RC_OK;
}

rc_status_t rc_mission_build_form(rc_mission_t *mission, rc_mission_form_t form,
                                  const rc_vessel_params_t *vessel, const rc_system_t *sys,
                                  const double *values, size_t steps) {
  if (form == RC_MISSION_DEMANDS) {
    return rc_mission_build_demands(mission, sys, values, steps);
  }
  return form == RC_MISSION_SPEEDS ? rc_mission_build(mission, vessel, sys, values, steps)
                                   : RC_E_INVALID_ARG;
}

rc_demand_t rc_mission_demand_at(const rc_mission_t *mission, double value) {
  assert(mission != NULL && value >= 0.0 && mission->stages >= 1);
  const double x = value;
  const double last = mission->form == RC_MISSION_SPEEDS ? mission->value_coeff * x * x * x
                                                         : mission->value_coeff * x;
  return chain_demand(last, mission->stages, mission->stage_efficiency, mission->stage_load);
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
    mission->demand_bound[t] = rc_mission_demand_at(mission, fmin(top, mission->value_max));
  }
  mission->demand_max[t] = mission->demand_bound[t];
}

rc_status_t rc_mission_set_speed_sd(rc_mission_t *mission, const double *sd_mps, size_t steps) {
  if (mission == NULL || sd_mps == NULL || steps > mission->steps || mission->stages == 0) {
    return RC_E_INVALID_ARG;
  }
  for (size_t t = 0; t < steps; t++) {
    if (!(sd_mps[t] >= 0.0 && sd_mps[t] <= mission->value_max)) {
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
      (count > 0 && (weights == NULL || factors == NULL)) || mission->stages == 0) {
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
      out->speed_mps[t] = fmin(factor * mission->speed_mps[t], mission->value_max);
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
