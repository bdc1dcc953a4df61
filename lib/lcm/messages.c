#include "reconf/messages.h"

#include <assert.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "reconf/constraints.h"
#include "reconf/wire.h"

#include "message_reject.h"

rc_status_t rc_message_reject(char *why, size_t why_size, const char *fmt, ...) {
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

/* The sea states: 0..RC_MAX_SEA_STATES, each weight and factor in range. */
static rc_status_t check_sea_states(const reconf_mission_t *msg, char *why, size_t why_size) {
  if (msg->sea_state_count < 0 || msg->sea_state_count > RC_MAX_SEA_STATES ||
      (msg->sea_state_count > 0 &&
       (msg->sea_state_weight == NULL || msg->sea_state_speed_factor == NULL))) {
    return rc_message_reject(why, why_size, "sea_state_count %d outside 0..%d",
                             msg->sea_state_count, RC_MAX_SEA_STATES);
  }
  for (int k = 0; k < msg->sea_state_count; k++) {
    const double w = msg->sea_state_weight[k], f = msg->sea_state_speed_factor[k];
    if (!(w > 0.0 && w <= RC_SEA_WEIGHT_MAX)) { /* NaN fails too */
      return rc_message_reject(why, why_size, "sea_state_weight[%d] = %g: must be in (0, %g]", k, w,
                               RC_SEA_WEIGHT_MAX);
    }
    if (!(f > 0.0 && f <= RC_SEA_FACTOR_MAX)) {
      return rc_message_reject(why, why_size, "sea_state_speed_factor[%d] = %g: must be in (0, %g]",
                               k, f, RC_SEA_FACTOR_MAX);
    }
  }
  return RC_OK;
}

rc_status_t rc_message_mission_apply(rc_mission_state_t *state, const reconf_mission_t *msg,
                                     const rc_vessel_params_t *vessel, const rc_system_t *sys,
                                     char *why, size_t why_size) {
  return rc_message_mission_apply_form(state, msg, RC_MISSION_SPEEDS, vessel, sys, why,
                                       why_size);
}

/* The mission built from the message's values (speeds through the vessel,
 * or stage 0's demands) with their standard deviations. */
static rc_status_t build_mission(rc_mission_t *built, rc_mission_form_t form,
                                 const rc_vessel_params_t *vessel, const rc_system_t *sys,
                                 const double *values, const double *sd, size_t steps) {
  rc_status_t st = rc_mission_build_form(built, form, vessel, sys, values, steps);
  return st != RC_OK ? st : rc_mission_set_speed_sd(built, sd, steps);
}

rc_status_t rc_message_mission_apply_form(rc_mission_state_t *state, const reconf_mission_t *msg,
                                          rc_mission_form_t form,
                                          const rc_vessel_params_t *vessel,
                                          const rc_system_t *sys, char *why, size_t why_size) {
  if (state == NULL || msg == NULL || sys == NULL ||
      (form != RC_MISSION_SPEEDS && form != RC_MISSION_DEMANDS) ||
      (vessel == NULL && form == RC_MISSION_SPEEDS)) { /* a demand mission needs none */
    return RC_E_INVALID_ARG;
  }
  /* a demand mission's speed_mps[] are stage 0's demands, in its unit */
  const double most = form == RC_MISSION_DEMANDS ? RC_MAX_DEMAND : RC_MAX_SPEED_MPS;
  const char *unit = form == RC_MISSION_DEMANDS ? sys->stage[0].unit : "m/s";
  if (!id_ok(msg->mission_id)) {
    return rc_message_reject(why, why_size, "mission_id: empty or longer than %d characters",
                             RC_MISSION_ID_MAX - 1);
  }
  const int update = state->known && strcmp(state->id, msg->mission_id) == 0;
  if (msg->total_steps < 1 || msg->total_steps > RC_MAX_STEPS) {
    return rc_message_reject(why, why_size, "total_steps %d outside 1..%d", msg->total_steps,
                             RC_MAX_STEPS);
  }
  if (update && (size_t)msg->total_steps != state->mission.steps) {
    return rc_message_reject(why, why_size, "total_steps %d differs from the known mission's %zu",
                             msg->total_steps, state->mission.steps);
  }
  if (msg->first_step < 0 || msg->first_step >= msg->total_steps || (!update && msg->first_step)) {
    return rc_message_reject(why, why_size,
                             "first_step %d: a new mission starts at 0, an update within it",
                             msg->first_step);
  }
  if (msg->speed_count != msg->total_steps - msg->first_step || msg->speed_mps == NULL) {
    return rc_message_reject(why, why_size,
                             "speed_count %d, expected total_steps - first_step = %d",
                             msg->speed_count, msg->total_steps - msg->first_step);
  }
  if ((msg->speed_sd_count != 0 && msg->speed_sd_count != msg->speed_count) ||
      (msg->speed_sd_count != 0 && msg->speed_sd_mps == NULL)) {
    return rc_message_reject(why, why_size, "speed_sd_count %d, expected 0 or speed_count = %d",
                             msg->speed_sd_count, msg->speed_count);
  }
  double speeds[RC_MAX_STEPS], sd[RC_MAX_STEPS];
  for (int t = 0; t < msg->total_steps; t++) {
    /* steps before first_step keep the known mission's sd; 0 sd values: known speeds */
    sd[t] = t < msg->first_step ? state->mission.speed_sd_mps[t]
            : msg->speed_sd_count ? msg->speed_sd_mps[t - msg->first_step]
                                  : 0.0;
    if (!isfinite(sd[t]) || sd[t] < 0.0 || sd[t] > most) {
      return rc_message_reject(why, why_size, "speed_sd_mps[%d] = %g: must be finite, 0 to %g %s",
                               t - msg->first_step, sd[t], most, unit);
    }
  }
  for (int t = 0; t < msg->total_steps; t++) {
    speeds[t] = t < msg->first_step ? state->mission.speed_mps[t]
                                    : msg->speed_mps[t - msg->first_step];
    if (!isfinite(speeds[t]) || speeds[t] < 0.0 || speeds[t] > most) {
      return rc_message_reject(why, why_size, "speed_mps[%d] = %g: must be finite, 0 to %g %s",
                               t - msg->first_step, speeds[t], most, unit);
    }
  }
  rc_status_t st = check_sea_states(msg, why, why_size);
  if (st != RC_OK) {
    return st;
  }
  rc_mission_t built;
  if (build_mission(&built, form, vessel, sys, speeds, sd, (size_t)msg->total_steps) != RC_OK) {
    return rc_message_reject(why, why_size,
                             "speed_mps: the vessel model has no solution for these speeds");
  }
  /* checked above: cannot fail; the message's set replaces the known one */
  st = rc_mission_set_sea_states(&built, msg->sea_state_weight, msg->sea_state_speed_factor,
                                 (size_t)msg->sea_state_count);
  assert(st == RC_OK);
  (void)st;
  state->mission = built;
  snprintf(state->id, sizeof state->id, "%s", msg->mission_id);
  state->known = 1;
  return RC_OK;
}

/* ---- raw bytes (reconf/wire.h) ---------------------------------------- */

rc_status_t rc_message_health_decode(const void *data, size_t size, size_t max_particles,
                                     reconf_health_estimate_t *out, char *why, size_t why_size) {
  if (out == NULL) {
    return RC_E_INVALID_ARG;
  }
  memset(out, 0, sizeof *out);
  if (data == NULL && size > 0) {
    return RC_E_INVALID_ARG;
  }
  const int64_t most = max_particles > (size_t)INT32_MAX ? INT32_MAX : (int64_t)max_particles;
  const rc_wire_override_t limits[] = {{"particle_count", most}, {"weight_count", most}};
  /* weight_count 0 or particle_count: the layout's zero_or */
  rc_status_t st = rc_wire_check(&rc_wire_health_estimate, data, size, limits, 2, NULL, why,
                                 why_size);
  if (st != RC_OK) {
    return st;
  }
  /* The structure is sound: lcm-gen's decoder reads exactly these bytes. */
  if (reconf_health_estimate_t_decode(data, 0, (int)size, out) != (int)size) {
    /* Not reachable for bytes that passed the walk above; out is leaked
     * rather than freed through pointers a partial decode leaves unset. */
    memset(out, 0, sizeof *out);
    return rc_message_reject(why, why_size, "lcm-gen's decoder refused the bytes");
  }
  return RC_OK;
}

/* The decoders of the one-dimensional types: checked, then lcm-gen's. */
#define CHECKED_DECODE(fn, type, layout)                                                           \
  rc_status_t fn(const void *data, size_t size, type *out, char *why, size_t why_size) {           \
    if (out == NULL) {                                                                             \
      return RC_E_INVALID_ARG;                                                                     \
    }                                                                                              \
    memset(out, 0, sizeof *out);                                                                   \
    if (data == NULL && size > 0) {                                                                \
      return RC_E_INVALID_ARG;                                                                     \
    }                                                                                              \
    rc_status_t st = rc_wire_check(&layout, data, size, NULL, 0, NULL, why, why_size);             \
    if (st != RC_OK) {                                                                             \
      return st;                                                                                   \
    }                                                                                              \
    if (type##_decode(data, 0, (int)size, out) != (int)size) {                                     \
      type##_decode_cleanup(out); /* not reachable for checked bytes */                            \
      memset(out, 0, sizeof *out);                                                                 \
      return rc_message_reject(why, why_size, "lcm-gen's decoder refused the bytes");              \
    }                                                                                              \
    return RC_OK;                                                                                  \
  }

CHECKED_DECODE(rc_message_mission_decode, reconf_mission_t, rc_wire_mission)
CHECKED_DECODE(rc_message_decision_decode, reconf_decision_t, rc_wire_decision)
CHECKED_DECODE(rc_message_status_decode, reconf_status_t, rc_wire_status)
CHECKED_DECODE(rc_message_advice_decode, reconf_advice_t, rc_wire_advice)

/* ---- health estimates ------------------------------------------------- */

rc_status_t rc_message_health_read(const reconf_health_estimate_t *msg,
                                   const rc_mission_state_t *mission, const rc_system_t *sys,
                                   int64_t last_sequence, rc_particles_t *out, char *why,
                                   size_t why_size) {
  if (msg == NULL || mission == NULL || sys == NULL || out == NULL) {
    return RC_E_INVALID_ARG;
  }
  if (out->state_dim != sys->state_dim || out->param_dim != sys->param_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  if (!mission->known) {
    return rc_message_reject(why, why_size, "no mission known yet");
  }
  if (msg->mission_id == NULL || strcmp(msg->mission_id, mission->id) != 0) {
    return rc_message_reject(why, why_size, "mission_id '%s' is not the known mission '%s'",
                             msg->mission_id ? msg->mission_id : "", mission->id);
  }
  if (msg->step < 0 || (size_t)msg->step >= mission->mission.steps) {
    return rc_message_reject(why, why_size, "step %d outside the mission's 0..%zu", msg->step,
                             mission->mission.steps - 1);
  }
  if (msg->sequence <= last_sequence) {
    return rc_message_reject(why, why_size, "sequence %lld is not above the last accepted %lld",
                             (long long)msg->sequence, (long long)last_sequence);
  }
  const uint64_t fingerprint = rc_system_fingerprint(sys);
  const int dims_differ = msg->state_dim < 0 || (size_t)msg->state_dim != sys->state_dim ||
                          msg->param_dim < 0 || (size_t)msg->param_dim != sys->param_dim;
  if ((uint64_t)msg->system_fingerprint != fingerprint) {
    char dims[96] = "";
    if (dims_differ) {
      snprintf(dims, sizeof dims, "; state_dim %d, param_dim %d where the system has %zu, %zu",
               msg->state_dim, msg->param_dim, sys->state_dim, sys->param_dim);
    }
    return rc_message_reject(why, why_size,
                             "system_fingerprint %016" PRIx64 " is not this system's %016" PRIx64
                             " (an estimate for another system)%s",
                             (uint64_t)msg->system_fingerprint, fingerprint, dims);
  }
  if (dims_differ) {
    return rc_message_reject(why, why_size,
                             "state_dim %d, param_dim %d where the system has %zu, %zu",
                             msg->state_dim, msg->param_dim, sys->state_dim, sys->param_dim);
  }
  const int n = msg->particle_count;
  if (n < 1 || (size_t)n > out->capacity) {
    return rc_message_reject(why, why_size, "particle_count %d outside 1..%zu", n, out->capacity);
  }
  if ((msg->states == NULL && sys->state_dim > 0) || (msg->params == NULL && sys->param_dim > 0)) {
    return rc_message_reject(why, why_size, "%s: missing",
                             msg->states == NULL ? "states" : "params");
  }
  rc_status_t st = rc_particles_check_rows(sys, 1, msg->states, sys->state_dim, (size_t)n, why, why_size);
  st = st ? st : rc_particles_check_rows(sys, 0, msg->params, sys->param_dim, (size_t)n, why, why_size);
  if (st != RC_OK) {
    return st;
  }
  if (msg->weight_count != 0 && msg->weight_count != n) {
    return rc_message_reject(why, why_size, "weight_count %d: must be 0 or particle_count %d",
                             msg->weight_count, n);
  }
  double weight_sum = 0.0;
  if (msg->weight_count) {
    rc_status_t st = rc_particles_check_values("weights", "particle weights", msg->weights, (size_t)n, why,
                                               why_size);
    if (st != RC_OK) {
      return st;
    }
    for (int i = 0; i < n; i++) {
      weight_sum += msg->weights[i];
    }
    if (!(weight_sum > 0.0) || !isfinite(weight_sum)) {
      return rc_message_reject(why, why_size, "weights: their sum must be positive and finite");
    }
  }
  /* Everything checked: only now touch `out`. */
  for (size_t d = 0; d < sys->state_dim; d++) {
    memcpy(out->state[d], msg->states[d], (size_t)n * sizeof(double));
  }
  for (size_t d = 0; d < sys->param_dim; d++) {
    memcpy(out->param[d], msg->params[d], (size_t)n * sizeof(double));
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

rc_status_t rc_message_health_fill(reconf_health_estimate_t *msg, const rc_system_t *sys,
                                   const rc_particles_t *set, const char *mission_id,
                                   int64_t sequence, int32_t step, int64_t timestamp_us) {
  if (msg == NULL || sys == NULL || set == NULL || mission_id == NULL) {
    return RC_E_INVALID_ARG;
  }
  if (set->state_dim != sys->state_dim || set->param_dim != sys->param_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  if (set->count < 1 || set->count > (size_t)INT32_MAX) {
    return RC_E_INVALID_ARG;
  }
  int equal = 1;
  for (size_t i = 1; i < set->count && equal; i++) {
    equal = set->weight[i] == set->weight[0];
  }
  memset(msg, 0, sizeof *msg);
  msg->timestamp_us = timestamp_us;
  msg->sequence = sequence;
  msg->mission_id = (char *)(uintptr_t)mission_id; /* lcm-gen's fields are not const */
  msg->step = step;
  msg->system_fingerprint = (int64_t)rc_system_fingerprint(sys);
  msg->particle_count = (int32_t)set->count;
  msg->state_dim = (int32_t)sys->state_dim;
  msg->param_dim = (int32_t)sys->param_dim;
  msg->states = (double **)(uintptr_t)set->state;
  msg->params = (double **)(uintptr_t)set->param;
  msg->weight_count = equal ? 0 : (int32_t)set->count;
  msg->weights = equal ? NULL : set->weight;
  return RC_OK;
}

/* ---- decisions -------------------------------------------------------- */

static int configuration_ok(const rc_system_t *sys, int c) {
  return c >= 0 && (size_t)c < sys->configurations;
}

void rc_message_decision_fill(reconf_decision_t *msg, rc_decision_storage_t *storage,
                              const rc_system_t *sys, const rc_plan_t *plan, int fallback,
                              const char *mission_id, int32_t step, int64_t health_sequence,
                              int64_t timestamp_us, int32_t status_code,
                              const char *status_text) {
  assert(msg != NULL && storage != NULL && sys != NULL && mission_id != NULL &&
         status_text != NULL);
  memset(msg, 0, sizeof *msg);
  int chosen = plan ? plan->chosen : fallback;
  chosen = configuration_ok(sys, chosen) ? chosen : -1;
  size_t steps = plan ? plan->steps : 1;
  steps = steps < 1 ? 1 : steps > RC_MAX_STEPS ? RC_MAX_STEPS : steps;
  for (size_t k = 0; k < steps; k++) {
    const int c = plan ? plan->plan[k] : fallback;
    storage->configuration[k] = (int16_t)(configuration_ok(sys, c) ? c : -1);
    storage->risk[k] = plan ? plan->predicted_risk[k] : -1.0; /* -1: not predicted */
  }
  for (size_t u = 0; u < sys->units && u < RC_MAX_UNITS; u++) {
    storage->unit_on[u] = (int8_t)(chosen >= 0 && rc_system_runs(sys, (size_t)chosen, u));
  }
  if (chosen >= 0) {
    rc_system_configuration_name(sys, (size_t)chosen, storage->name, sizeof storage->name);
  } else {
    snprintf(storage->name, sizeof storage->name, "none");
  }
  msg->timestamp_us = timestamp_us;
  msg->mission_id = (char *)(uintptr_t)mission_id; /* lcm-gen's fields are not const */
  msg->step = step;
  msg->health_sequence = health_sequence;
  msg->system_fingerprint = (int64_t)rc_system_fingerprint(sys);
  msg->configuration = (int16_t)chosen;
  msg->configuration_name = storage->name;
  msg->unit_count = (int16_t)sys->units;
  msg->unit_on = storage->unit_on;
  msg->predicted_risk = plan ? plan->predicted_risk[0] : -1.0;
  msg->plan_steps = (int32_t)steps;
  msg->plan_configuration = storage->configuration;
  msg->plan_risk = storage->risk;
  msg->iterations = plan ? (int64_t)plan->stats.iterations : 0;
  msg->nodes = plan ? (int64_t)plan->stats.nodes : 0;
  msg->arena_bytes = plan ? (int64_t)plan->stats.arena_bytes : 0;
  msg->decision_s = plan ? plan->stats.seconds : 0.0;
  msg->status_code = status_code;
  msg->status_text = (char *)(uintptr_t)status_text;
}

void rc_message_decision_explain(reconf_decision_t *msg, rc_decision_storage_t *storage,
                                 const rc_alternative_t *alternatives, size_t count) {
  assert(msg != NULL && storage != NULL && (alternatives != NULL || count == 0));
  count = count > RC_MAX_CONFIGURATIONS ? RC_MAX_CONFIGURATIONS : count;
  for (size_t k = 0; k < count; k++) {
    const rc_alternative_t *a = &alternatives[k];
    storage->alt_configuration[k] = (int16_t)a->configuration;
    storage->alt_visits[k] = (int64_t)a->visits;
    storage->alt_value[k] = a->visits && isfinite(a->value) ? a->value : 0.0;
    storage->alt_risk[k] = isfinite(a->continuation_risk) ? a->continuation_risk : -1.0;
    storage->alt_success[k] = isfinite(a->continuation_success) ? a->continuation_success : -1.0;
    storage->alt_exact[k] = (int16_t)(a->continuation_exact != 0);
  }
  msg->alternative_count = (int16_t)count;
  msg->alternative_configuration = storage->alt_configuration;
  msg->alternative_visits = storage->alt_visits;
  msg->alternative_value = storage->alt_value;
  msg->alternative_continuation_risk = storage->alt_risk;
  msg->alternative_continuation_success = storage->alt_success;
  msg->alternative_exact = storage->alt_exact;
}

/* With reconfiguration constraints (docs/constraints.md) the root's
 * alternatives are what the sender's history admits, which the reader does
 * not know: any of the step's allowed configurations in index order, the
 * decision's among them. The list is narrowed to them in place. */
static rc_status_t admitted_alternatives(const reconf_decision_t *msg, uint16_t *allowed,
                                         size_t *allowed_count, int configuration, char *why,
                                         size_t why_size) {
  const int n = msg->alternative_count;
  if (n <= 0 || (size_t)n > *allowed_count || msg->alternative_configuration == NULL) {
    return RC_OK; /* the count check below says what is wrong */
  }
  size_t j = 0;
  int has_chosen = 0;
  for (int k = 0; k < n; k++) {
    while (j < *allowed_count && allowed[j] != msg->alternative_configuration[k]) {
      j++;
    }
    if (j == *allowed_count) {
      return rc_message_reject(why, why_size,
                               "alternative_configuration[%d] = %d: not an allowed "
                               "configuration after the one before",
                               k, msg->alternative_configuration[k]);
    }
    has_chosen |= allowed[j] == configuration;
    allowed[k] = allowed[j++]; /* narrowed in place: k <= j */
  }
  if (!has_chosen) {
    return rc_message_reject(why, why_size,
                             "alternative_configuration: the decision's %d is not among them",
                             configuration);
  }
  *allowed_count = (size_t)n;
  return RC_OK;
}

/* The alternatives of a decision (rc_message_decision_read's last checks). */
static rc_status_t check_alternatives(const reconf_decision_t *msg, const uint16_t *allowed,
                                      size_t allowed_count, char *why, size_t why_size) {
  const int n = msg->alternative_count;
  if (n == 0) {
    return RC_OK;
  }
  if (n < 0 || (size_t)n != allowed_count || msg->alternative_configuration == NULL ||
      msg->alternative_visits == NULL || msg->alternative_value == NULL ||
      msg->alternative_continuation_risk == NULL ||
      msg->alternative_continuation_success == NULL || msg->alternative_exact == NULL) {
    return rc_message_reject(why, why_size,
                             "alternative_count %d: the step allows %zu configurations", n,
                             allowed_count);
  }
  int64_t visits = 0;
  for (int k = 0; k < n; k++) {
    const double v = msg->alternative_value[k], r = msg->alternative_continuation_risk[k];
    if (msg->alternative_configuration[k] != (int)allowed[k]) {
      return rc_message_reject(why, why_size, "alternative_configuration[%d] = %d: expected %d", k,
                               msg->alternative_configuration[k], (int)allowed[k]);
    }
    if (msg->alternative_visits[k] < 0 || msg->alternative_visits[k] > msg->iterations) {
      return rc_message_reject(why, why_size,
                               "alternative_visits[%d] = %" PRId64 " outside 0..iterations", k,
                               msg->alternative_visits[k]);
    }
    if (!isfinite(v) || v > 0.0) {
      return rc_message_reject(why, why_size, "alternative_value[%d] = %g: must be finite and <= 0",
                               k, v);
    }
    if (!(r == -1.0 || (r >= 0.0 && r <= (double)msg->plan_steps))) {
      return rc_message_reject(why, why_size, "alternative_continuation_risk[%d] = %g: -1 or 0..%d",
                               k, r, msg->plan_steps);
    }
    const double s = msg->alternative_continuation_success[k];
    if (!(s == -1.0 || (s >= 0.0 && s <= 1.0))) {
      return rc_message_reject(why, why_size,
                               "alternative_continuation_success[%d] = %g: -1 or 0..1", k, s);
    }
    if (msg->alternative_exact[k] != 0 && msg->alternative_exact[k] != 1) {
      return rc_message_reject(why, why_size, "alternative_exact[%d] = %d: 0 or 1", k,
                               msg->alternative_exact[k]);
    }
    /* With several threads the visits are the answering search's share. The
     * sum is checked as it grows: each term is <= iterations, so comparing
     * before adding cannot overflow (a sum of huge claimed visits could). */
    if (msg->alternative_visits[k] > msg->iterations - visits) {
      return rc_message_reject(why, why_size,
                               "alternative_visits add up to more than iterations %" PRId64
                               " (at alternative %d)",
                               msg->iterations, k);
    }
    visits += msg->alternative_visits[k];
  }
  return RC_OK;
}

rc_status_t rc_message_decision_read(const reconf_decision_t *msg, const rc_system_t *sys,
                                     size_t step, int *configuration, char *why,
                                     size_t why_size) {
  if (msg == NULL || sys == NULL || configuration == NULL) {
    return RC_E_INVALID_ARG;
  }
  const uint64_t fingerprint = rc_system_fingerprint(sys);
  if ((uint64_t)msg->system_fingerprint != fingerprint) {
    return rc_message_reject(why, why_size,
                             "system_fingerprint %016" PRIx64 " is not this system's %016" PRIx64
                             " (the daemon plans for another system)",
                             (uint64_t)msg->system_fingerprint, fingerprint);
  }
  const int c = msg->configuration;
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  size_t allowed_count = rc_system_allowed_list(sys, step, allowed);
  if (c == -1) {
    if (allowed_count > 0) {
      return rc_message_reject(why, why_size, "configuration -1 (none), but step %zu allows %zu",
                               step, allowed_count);
    }
  } else if (!configuration_ok(sys, c)) {
    return rc_message_reject(why, why_size, "configuration %d outside -1..%zu", c,
                             sys->configurations - 1);
  } else if (!rc_system_allowed(sys, (size_t)c, step)) {
    char name[RC_CONFIGURATION_NAME_MAX];
    return rc_message_reject(why, why_size, "configuration %d (%s) is not allowed at step %zu", c,
                             rc_system_configuration_name(sys, (size_t)c, name, sizeof name), step);
  }
  char name[RC_CONFIGURATION_NAME_MAX];
  if (c >= 0) {
    rc_system_configuration_name(sys, (size_t)c, name, sizeof name);
  } else {
    snprintf(name, sizeof name, "none");
  }
  if (msg->configuration_name == NULL || strcmp(msg->configuration_name, name) != 0) {
    return rc_message_reject(why, why_size,
                             "configuration_name '%s' is not configuration %d's '%s'",
                             msg->configuration_name ? msg->configuration_name : "", c, name);
  }
  if (msg->unit_count < 0 || (size_t)msg->unit_count != sys->units ||
      (msg->unit_on == NULL && msg->unit_count > 0)) {
    return rc_message_reject(why, why_size, "unit_count %d: the system has %zu units",
                             msg->unit_count, sys->units);
  }
  for (size_t u = 0; u < sys->units; u++) {
    const int on = c >= 0 && rc_system_runs(sys, (size_t)c, u);
    if ((msg->unit_on[u] != 0) != on) {
      return rc_message_reject(why, why_size,
                               "unit_on[%zu] (%s) = %d disagrees with configuration %s", u,
                               sys->unit[u].name, msg->unit_on[u], name);
    }
  }
  rc_status_t st = rc_constraints_any(sys) ? admitted_alternatives(msg, allowed, &allowed_count,
                                                                    c, why, why_size)
                                          : RC_OK;
  st = st ? st : check_alternatives(msg, allowed, allowed_count, why, why_size);
  if (st != RC_OK) {
    return st;
  }
  *configuration = c;
  return RC_OK;
}
