/* Counter-based demand draws (demand.h).
 * 1. Key: seed, particle and step make one 64-bit counter; two rounds of
 *    the splitmix64 finaliser on it and on it with a second constant give
 *    two independent 53-bit uniforms in (0, 1).
 * 2. Normal: Box-Muller on the two uniforms, clamped to +-RC_DEMAND_Z_MAX.
 * 3. Sea state: one more uniform from (seed, particle) alone, under another
 *    salt, picks the particle's state for the whole mission.
 * 4. Demand: value = f (mean + sd z) clamped to [0, value_max] (a speed or
 *    stage 0's demand), then the mission's law and chain (mission.h). */
#include "reconf/demand.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#define RC_TWO_PI 6.28318530717958647692

static const char *const model_names[RC_DEMAND_MODELS] = {"distribution", "mean"};

const char *rc_demand_model_name(rc_demand_model_t model) {
  return (unsigned)model < RC_DEMAND_MODELS ? model_names[model] : NULL;
}

rc_status_t rc_demand_model_parse(const char *name, rc_demand_model_t *out) {
  for (int i = 0; name != NULL && out != NULL && i < RC_DEMAND_MODELS; i++) {
    if (strcmp(model_names[i], name) == 0) {
      *out = (rc_demand_model_t)i;
      return RC_OK;
    }
  }
  return RC_E_NOT_FOUND;
}

static uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/* A uniform in (0, 1), never 0 (log below) nor 1. */
static double open_uniform(uint64_t bits) {
  return ((double)(bits >> 11) + 0.5) * 0x1.0p-53;
}

double rc_demand_normal(uint64_t seed, size_t particle, size_t step) {
  /* Distinct counters for every (particle, step) with step < RC_MAX_STEPS. */
  const uint64_t counter = (uint64_t)particle * RC_MAX_STEPS + (uint64_t)step;
  const uint64_t key = mix64(seed ^ 0x64656d616e642121ULL) + counter * 0x9E3779B97F4A7C15ULL;
  const double u1 = open_uniform(mix64(key));
  const double u2 = open_uniform(mix64(key ^ 0xD1B54A32D192ED03ULL));
  const double z = sqrt(-2.0 * log(u1)) * cos(RC_TWO_PI * u2);
  return fmax(-RC_DEMAND_Z_MAX, fmin(RC_DEMAND_Z_MAX, z));
}

double rc_demand_sea_uniform(uint64_t seed, size_t particle) {
  const uint64_t key =
      mix64(seed ^ 0x7365616472617773ULL) + (uint64_t)particle * 0x9E3779B97F4A7C15ULL;
  return (double)(mix64(key) >> 11) * 0x1.0p-53; /* [0, 1) */
}

size_t rc_demand_sea_state(const rc_mission_t *mission, size_t particle) {
  assert(mission != NULL);
  return mission->sea_states == 0
             ? 0
             : rc_mission_sea_state_of(mission,
                                       rc_demand_sea_uniform(mission->demand_seed, particle));
}

/* f (mean + sd z) on [0, value_max]. */
static double speed_of(const rc_mission_t *mission, size_t step, double factor, double z) {
  const double u = factor * (mission->speed_mps[step] + mission->speed_sd_mps[step] * z);
  return fmax(0.0, fmin(mission->value_max, u));
}

/* The factor of sea state k, 1 when the mission has none. */
static double factor_of(const rc_mission_t *mission, size_t k) {
  return mission->sea_states > 0 ? mission->sea_factor[k] : 1.0;
}

double rc_demand_speed(const rc_mission_t *mission, size_t particle, size_t step) {
  assert(mission != NULL && step < mission->steps);
  if (!rc_mission_step_uncertain(mission, step)) {
    return mission->speed_mps[step];
  }
  const double z = mission->speed_sd_mps[step] > 0.0
                       ? rc_demand_normal(mission->demand_seed, particle, step)
                       : 0.0;
  return speed_of(mission, step, factor_of(mission, rc_demand_sea_state(mission, particle)), z);
}

rc_demand_t rc_demand_draw(const rc_mission_t *mission, size_t particle, size_t step) {
  assert(mission != NULL && step < mission->steps);
  if (!rc_mission_step_uncertain(mission, step)) {
    return mission->demand[step];
  }
  return rc_mission_demand_at(mission, rc_demand_speed(mission, particle, step));
}

void rc_demand_step_key(const rc_mission_t *mission, size_t step, rc_demand_key_t *key) {
  assert(mission != NULL && step < mission->steps && key != NULL);
  memset(key, 0, sizeof *key); /* unused entries compare equal */
  key->seed = mission->demand_seed;
  key->step = step;
  key->uncertain = (uint64_t)rc_mission_step_uncertain(mission, step);
  key->mean = mission->speed_mps[step];
  key->sd = mission->speed_sd_mps[step];
  key->sea_states = mission->sea_states;
  for (size_t k = 0; k < mission->sea_states && k < RC_MAX_SEA_STATES; k++) {
    key->sea_factor[k] = mission->sea_factor[k];
    key->sea_cdf[k] = mission->sea_cdf[k];
  }
  key->form = (uint64_t)mission->form;
  key->value_coeff = mission->value_coeff;
  key->value_max = mission->value_max;
  key->stages = mission->stages;
  for (size_t s = 0; s < mission->stages && s < RC_MAX_STAGES; s++) {
    key->stage_efficiency[s] = mission->stage_efficiency[s];
    key->stage_load[s] = mission->stage_load[s];
  }
}

int rc_demand_key_equal(const rc_demand_key_t *a, const rc_demand_key_t *b) {
  assert(a != NULL && b != NULL);
  return memcmp(a, b, sizeof *a) == 0;
}

rc_demand_t rc_demand_sample(const rc_mission_t *mission, size_t step, size_t sea_state,
                             rc_rng_t *rng, double *speed_mps) {
  assert(mission != NULL && step < mission->steps && rng != NULL);
  assert(mission->sea_states == 0 || sea_state < mission->sea_states);
  if (!rc_mission_step_uncertain(mission, step)) {
    if (speed_mps != NULL) {
      *speed_mps = mission->speed_mps[step];
    }
    return mission->demand[step];
  }
  double z = 0.0;
  if (mission->speed_sd_mps[step] > 0.0) {
    z = fmax(-RC_DEMAND_Z_MAX, fmin(RC_DEMAND_Z_MAX, rc_rng_normal(rng, 0.0, 1.0)));
  }
  const double u = speed_of(mission, step, factor_of(mission, sea_state), z);
  if (speed_mps != NULL) {
    *speed_mps = u;
  }
  return rc_mission_demand_at(mission, u);
}
