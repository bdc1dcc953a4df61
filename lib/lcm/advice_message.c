/* The advice message (lcmtypes/reconf_advice_t.lcm, docs/advice.md): filled
 * from a library advice, and every field of a received one checked before
 * its speeds are used (reconf/messages.h). */
#include "reconf/messages.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "message_reject.h"

void rc_message_advice_fill(reconf_advice_t *msg, rc_advice_storage_t *storage,
                            const rc_system_t *sys, const rc_advice_t *advice,
                            const char *mission_id, int64_t health_sequence,
                            int64_t timestamp_us) {
  const size_t count = advice->steps - advice->step;
  for (size_t k = 0; k < count; k++) {
    storage->speed[k] = advice->speed_mps[advice->step + k];
    storage->configuration[k] = (int16_t)advice->plan.plan[k];
    storage->risk[k] = advice->plan.predicted_risk[k];
  }
  *msg = (reconf_advice_t){
      .timestamp_us = timestamp_us,
      .mission_id = (char *)mission_id,
      .step = (int32_t)advice->step,
      .health_sequence = health_sequence,
      .system_fingerprint = (int64_t)rc_system_fingerprint(sys),
      .reached = (int8_t)advice->reached,
      .success_before = advice->success_before,
      .success = advice->success,
      .lowered_m = advice->lowered_m,
      .given_up_m = advice->given_up_m,
      .added_steps = (int32_t)advice->added_steps,
      .changed_steps = (int32_t)advice->changed_steps,
      .speed_count = (int32_t)count,
      .speed_mps = storage->speed,
      .plan_configuration = storage->configuration,
      .plan_risk = storage->risk,
      .advice_s = advice->seconds,
  };
}

static int fraction_ok(double p) { return p >= 0.0 && p <= 1.0; }
static int distance_ok(double m) { return isfinite(m) && m >= 0.0; }

/* The scalar fields. */
static rc_status_t check_scalars(const reconf_advice_t *msg, const rc_system_t *sys, size_t step,
                                 char *why, size_t why_size) {
  if ((uint64_t)msg->system_fingerprint != rc_system_fingerprint(sys)) {
    return rc_message_reject(why, why_size, "system_fingerprint %016llx is not this system's",
                             (unsigned long long)msg->system_fingerprint);
  }
  if (msg->step < 0 || (size_t)msg->step != step) {
    return rc_message_reject(why, why_size, "step %d is not the decided step %zu", (int)msg->step,
                             step);
  }
  if (msg->speed_count < 1 || (size_t)msg->speed_count > RC_MAX_STEPS - step) {
    return rc_message_reject(why, why_size, "speed_count %d outside 1..%zu", (int)msg->speed_count,
                             RC_MAX_STEPS - step);
  }
  if (!fraction_ok(msg->success_before) || !fraction_ok(msg->success)) {
    return rc_message_reject(why, why_size, "success_before or success outside [0, 1]");
  }
  if (!distance_ok(msg->lowered_m) || !distance_ok(msg->given_up_m) ||
      msg->given_up_m > msg->lowered_m) {
    return rc_message_reject(why, why_size,
                             "lowered_m and given_up_m must be finite, >= 0, given_up_m "
                             "<= lowered_m");
  }
  if (msg->added_steps < 0 || msg->added_steps > msg->speed_count || msg->changed_steps < 0 ||
      msg->changed_steps > msg->speed_count) {
    return rc_message_reject(why, why_size,
                             "added_steps %d or changed_steps %d outside 0..speed_count",
                             (int)msg->added_steps, (int)msg->changed_steps);
  }
  if (!distance_ok(msg->advice_s)) {
    return rc_message_reject(why, why_size, "advice_s must be finite and >= 0");
  }
  return RC_OK;
}

rc_status_t rc_message_advice_read(const reconf_advice_t *msg, const rc_system_t *sys,
                                   size_t step, const double *current, double *speed_mps,
                                   size_t *steps, char *why, size_t why_size) {
  if (msg == NULL || sys == NULL || current == NULL || speed_mps == NULL || steps == NULL ||
      step >= RC_MAX_STEPS) {
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = check_scalars(msg, sys, step, why, why_size);
  if (st != RC_OK) {
    return st;
  }
  const size_t count = (size_t)msg->speed_count;
  for (size_t k = 0; k < count; k++) {
    if (!(msg->speed_mps[k] >= 0.0 && msg->speed_mps[k] <= RC_MAX_SPEED_MPS)) {
      return rc_message_reject(why, why_size, "speed_mps[%zu] outside 0..%g m/s", k,
                               RC_MAX_SPEED_MPS);
    }
    const int c = msg->plan_configuration[k];
    if (c < -1 || c >= (int)sys->configurations) {
      return rc_message_reject(why, why_size, "plan_configuration[%zu] %d outside -1..%zu", k, c,
                               sys->configurations - 1);
    }
    if (c >= 0 && !rc_system_allowed(sys, (size_t)c, step + k)) {
      return rc_message_reject(
          why, why_size, "plan_configuration[%zu] %d is not allowed at step %zu", k, c, step + k);
    }
    if (!fraction_ok(msg->plan_risk[k])) {
      return rc_message_reject(why, why_size, "plan_risk[%zu] outside [0, 1]", k);
    }
  }
  memcpy(speed_mps, current, step * sizeof(double));
  memcpy(speed_mps + step, msg->speed_mps, count * sizeof(double));
  *steps = step + count;
  return RC_OK;
}
