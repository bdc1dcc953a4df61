#include "reconf/messages.h"

#include <assert.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static rc_status_t reject(char *why, size_t why_size, const char *fmt, ...) {
  if (why != NULL && why_size > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, why_size, fmt, ap);
    va_end(ap);
  }
  return RC_E_INVALID_ARG;
}

static int id_ok(const char *id) {
  return id != NULL && id[0] != '\0' && strlen(id) < RC_MISSION_ID_MAX;
}

rc_status_t rc_message_mission_apply(rc_mission_state_t *state, const reconf_mission_t *msg,
                                     const rc_vessel_params_t *vessel,
                                     const rc_propulsion_params_t *propulsion, char *why,
                                     size_t why_size) {
  if (state == NULL || msg == NULL || vessel == NULL || propulsion == NULL) {
    return RC_E_INVALID_ARG;
  }
  if (!id_ok(msg->mission_id)) {
    return reject(why, why_size, "mission_id: empty or longer than %d characters",
                  RC_MISSION_ID_MAX - 1);
  }
  const int update = state->known && strcmp(state->id, msg->mission_id) == 0;
  if (msg->total_steps < 1 || msg->total_steps > RC_MAX_STEPS) {
    return reject(why, why_size, "total_steps %d outside 1..%d", msg->total_steps, RC_MAX_STEPS);
  }
  if (update && (size_t)msg->total_steps != state->mission.steps) {
    return reject(why, why_size, "total_steps %d differs from the known mission's %zu",
                  msg->total_steps, state->mission.steps);
  }
  if (msg->first_step < 0 || msg->first_step >= msg->total_steps || (!update && msg->first_step)) {
    return reject(why, why_size, "first_step %d: a new mission starts at 0, an update within it",
                  msg->first_step);
  }
  if (msg->speed_count != msg->total_steps - msg->first_step || msg->speed_mps == NULL) {
    return reject(why, why_size, "speed_count %d, expected total_steps - first_step = %d",
                  msg->speed_count, msg->total_steps - msg->first_step);
  }
  double speeds[RC_MAX_STEPS];
  for (int t = 0; t < msg->total_steps; t++) {
    speeds[t] = t < msg->first_step ? state->mission.speed_mps[t]
                                    : msg->speed_mps[t - msg->first_step];
    if (!isfinite(speeds[t]) || speeds[t] < 0.0) {
      return reject(why, why_size, "speed_mps[%d] = %g: must be finite and >= 0",
                    t - msg->first_step, speeds[t]);
    }
  }
  rc_mission_t built;
  if (rc_mission_build(&built, vessel, propulsion, speeds, (size_t)msg->total_steps) != RC_OK) {
    return reject(why, why_size, "speed_mps: the vessel model has no solution for these speeds");
  }
  state->mission = built;
  snprintf(state->id, sizeof state->id, "%s", msg->mission_id);
  state->known = 1;
  return RC_OK;
}

/* One array of the estimate: present, finite, and >= 0 when `nonneg`. */
static rc_status_t check_array(const char *name, const double *v, int n, int nonneg, char *why,
                               size_t why_size) {
  if (v == NULL && n > 0) {
    return reject(why, why_size, "%s: missing", name);
  }
  for (int i = 0; i < n; i++) {
    if (!isfinite(v[i])) {
      return reject(why, why_size, "%s[%d]: NaN or infinity", name, i);
    }
    if (nonneg && v[i] < 0.0) {
      return reject(why, why_size, "%s[%d] = %g: must be >= 0", name, i, v[i]);
    }
  }
  return RC_OK;
}

rc_status_t rc_message_health_read(const reconf_health_estimate_t *msg,
                                   const rc_mission_state_t *mission, int64_t last_sequence,
                                   rc_particles_t *out, char *why, size_t why_size) {
  if (msg == NULL || mission == NULL || out == NULL) {
    return RC_E_INVALID_ARG;
  }
  if (!mission->known) {
    return reject(why, why_size, "no mission known yet");
  }
  if (msg->mission_id == NULL || strcmp(msg->mission_id, mission->id) != 0) {
    return reject(why, why_size, "mission_id '%s' is not the known mission '%s'",
                  msg->mission_id ? msg->mission_id : "", mission->id);
  }
  if (msg->step < 0 || (size_t)msg->step >= mission->mission.steps) {
    return reject(why, why_size, "step %d outside the mission's 0..%zu", msg->step,
                  mission->mission.steps - 1);
  }
  if (msg->sequence <= last_sequence) {
    return reject(why, why_size, "sequence %lld is not above the last accepted %lld",
                  (long long)msg->sequence, (long long)last_sequence);
  }
  const int n = msg->particle_count;
  if (n < 1 || (size_t)n > out->capacity) {
    return reject(why, why_size, "particle_count %d outside 1..%zu", n, out->capacity);
  }
  const struct {
    const char *name;
    const double *values;
    double *dst;
  } fields[] = {
      {"leak_area_1_m2", msg->leak_area_1_m2, out->state[RC_L1]},
      {"leak_area_2_m2", msg->leak_area_2_m2, out->state[RC_L2]},
      {"eccentricity_1", msg->eccentricity_1, out->state[RC_E1]},
      {"eccentricity_2", msg->eccentricity_2, out->state[RC_E2]},
      {"c_p_1", msg->c_p_1, out->param[RC_CP1]},
      {"c_n_1", msg->c_n_1, out->param[RC_CN1]},
      {"c_p_2", msg->c_p_2, out->param[RC_CP2]},
      {"c_n_2", msg->c_n_2, out->param[RC_CN2]},
      {"alpha_1", msg->alpha_1, out->param[RC_ALPHA1]},
      {"alpha_2", msg->alpha_2, out->param[RC_ALPHA2]},
  };
  const size_t field_count = sizeof fields / sizeof fields[0];
  for (size_t f = 0; f < field_count; f++) {
    rc_status_t st = check_array(fields[f].name, fields[f].values, n, 1, why, why_size);
    if (st != RC_OK) {
      return st;
    }
  }
  if (msg->weight_count != 0 && msg->weight_count != n) {
    return reject(why, why_size, "weight_count %d: must be 0 or particle_count %d",
                  msg->weight_count, n);
  }
  double weight_sum = 0.0;
  if (msg->weight_count) {
    rc_status_t st = check_array("weights", msg->weights, n, 1, why, why_size);
    if (st != RC_OK) {
      return st;
    }
    for (int i = 0; i < n; i++) {
      weight_sum += msg->weights[i];
    }
    if (!(weight_sum > 0.0) || !isfinite(weight_sum)) {
      return reject(why, why_size, "weights: their sum must be positive and finite");
    }
  }
  /* Everything checked: only now touch `out`. */
  for (size_t f = 0; f < field_count; f++) {
    memcpy(fields[f].dst, fields[f].values, (size_t)n * sizeof(double));
  }
  out->count = (size_t)n;
  if (msg->weight_count) {
    for (int i = 0; i < n; i++) {
      out->weight[i] = msg->weights[i] / weight_sum;
    }
  } else {
    rc_particles_set_uniform_weights(out);
  }
  return RC_OK;
}

void rc_message_decision_fill(reconf_decision_t *msg, rc_decision_storage_t *storage,
                              const rc_plan_t *plan, rc_configuration_t fallback,
                              const char *mission_id, int32_t step, int64_t health_sequence,
                              int64_t timestamp_us, int32_t status_code,
                              const char *status_text) {
  assert(msg != NULL && storage != NULL && mission_id != NULL && status_text != NULL);
  memset(msg, 0, sizeof *msg);
  const rc_configuration_t chosen = plan ? plan->chosen : fallback;
  const size_t steps = plan ? plan->steps : 1;
  for (size_t k = 0; k < steps && k < RC_MAX_STEPS; k++) {
    const rc_configuration_t c = plan ? plan->plan[k] : fallback;
    storage->engines[k] = (int8_t)c.engines;
    storage->motors[k] = (int8_t)c.motors;
    storage->risk[k] = plan ? plan->predicted_risk[k] : -1.0; /* -1: not predicted */
  }
  msg->timestamp_us = timestamp_us;
  msg->mission_id = (char *)(uintptr_t)mission_id; /* lcm-gen's field is not const */
  msg->step = step;
  msg->health_sequence = health_sequence;
  msg->engines = (int8_t)chosen.engines;
  msg->motors = (int8_t)chosen.motors;
  msg->predicted_risk = plan ? plan->predicted_risk[0] : -1.0;
  msg->plan_steps = (int32_t)steps;
  msg->plan_engines = storage->engines;
  msg->plan_motors = storage->motors;
  msg->plan_risk = storage->risk;
  msg->iterations = plan ? (int64_t)plan->stats.iterations : 0;
  msg->nodes = plan ? (int64_t)plan->stats.nodes : 0;
  msg->arena_bytes = plan ? (int64_t)plan->stats.arena_bytes : 0;
  msg->decision_s = plan ? plan->stats.seconds : 0.0;
  msg->status_code = status_code;
  msg->status_text = (char *)(uintptr_t)status_text;
}
