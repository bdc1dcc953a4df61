#include "reconf/wire.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "reconf/messages.h" /* RC_MISSION_ID_MAX */
#include "reconf/particles.h"
#include "reconf/system.h"
#include "reconf_advice_t.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

/* ---- the layouts (lcmtypes/ (the .lcm files); tests/test_wire.c compares them) ------ */

#define SCALAR(n, k) {.name = n, .kind = k}
#define COUNT(n, k, lo, hi) {.name = n, .kind = k, .bounded = 1, .min = lo, .max = hi}
#define STRING(n, most) {.name = n, .kind = RC_WIRE_STRING, .max = most}
#define ARRAY(n, k, d0) {.name = n, .kind = k, .dim = {d0, NULL}}
#define ARRAY2(n, k, d0, d1) {.name = n, .kind = k, .dim = {d0, d1}}

static int64_t health_hash(void) { return __reconf_health_estimate_t_get_hash(); }
static int64_t mission_hash(void) { return __reconf_mission_t_get_hash(); }
static int64_t decision_hash(void) { return __reconf_decision_t_get_hash(); }
static int64_t status_hash(void) { return __reconf_status_t_get_hash(); }
static int64_t advice_hash(void) { return __reconf_advice_t_get_hash(); }

static const rc_wire_field_t health_fields[] = {
    SCALAR("timestamp_us", RC_WIRE_INT64),
    SCALAR("sequence", RC_WIRE_INT64),
    STRING("mission_id", RC_MISSION_ID_MAX),
    SCALAR("step", RC_WIRE_INT32),
    SCALAR("system_fingerprint", RC_WIRE_INT64),
    COUNT("particle_count", RC_WIRE_INT32, 1, RC_MAX_PARTICLES),
    COUNT("state_dim", RC_WIRE_INT32, 0, RC_MAX_STATE_DIM),
    COUNT("param_dim", RC_WIRE_INT32, 0, RC_MAX_PARAM_DIM),
    ARRAY2("states", RC_WIRE_DOUBLE, "state_dim", "particle_count"),
    ARRAY2("params", RC_WIRE_DOUBLE, "param_dim", "particle_count"),
    {.name = "weight_count", .kind = RC_WIRE_INT32, .bounded = 1, .min = 0,
     .max = RC_MAX_PARTICLES, .zero_or = "particle_count"},
    ARRAY("weights", RC_WIRE_DOUBLE, "weight_count"),
};

static const rc_wire_field_t mission_fields[] = {
    SCALAR("timestamp_us", RC_WIRE_INT64),
    STRING("mission_id", RC_MISSION_ID_MAX),
    SCALAR("total_steps", RC_WIRE_INT32),
    SCALAR("first_step", RC_WIRE_INT32),
    COUNT("speed_count", RC_WIRE_INT32, 0, RC_MAX_STEPS),
    ARRAY("speed_mps", RC_WIRE_DOUBLE, "speed_count"),
    {.name = "speed_sd_count", .kind = RC_WIRE_INT32, .bounded = 1, .min = 0,
     .max = RC_MAX_STEPS, .zero_or = "speed_count"},
    ARRAY("speed_sd_mps", RC_WIRE_DOUBLE, "speed_sd_count"),
    COUNT("sea_state_count", RC_WIRE_INT32, 0, RC_MAX_SEA_STATES),
    ARRAY("sea_state_weight", RC_WIRE_DOUBLE, "sea_state_count"),
    ARRAY("sea_state_speed_factor", RC_WIRE_DOUBLE, "sea_state_count"),
};

static const rc_wire_field_t decision_fields[] = {
    SCALAR("timestamp_us", RC_WIRE_INT64),
    STRING("mission_id", RC_MISSION_ID_MAX),
    SCALAR("step", RC_WIRE_INT32),
    SCALAR("health_sequence", RC_WIRE_INT64),
    SCALAR("system_fingerprint", RC_WIRE_INT64),
    SCALAR("configuration", RC_WIRE_INT16),
    STRING("configuration_name", RC_CONFIGURATION_NAME_MAX),
    /* at least 1: a system has units, and lcm-gen copies an int8 array with memcpy,
     * which for 0 elements it would hand a NULL destination (undefined behaviour) */
    COUNT("unit_count", RC_WIRE_INT16, 1, RC_MAX_UNITS),
    ARRAY("unit_on", RC_WIRE_INT8, "unit_count"),
    SCALAR("predicted_risk", RC_WIRE_DOUBLE),
    COUNT("plan_steps", RC_WIRE_INT32, 0, RC_MAX_STEPS),
    ARRAY("plan_configuration", RC_WIRE_INT16, "plan_steps"),
    ARRAY("plan_risk", RC_WIRE_DOUBLE, "plan_steps"),
    SCALAR("iterations", RC_WIRE_INT64),
    SCALAR("nodes", RC_WIRE_INT64),
    SCALAR("arena_bytes", RC_WIRE_INT64),
    SCALAR("decision_s", RC_WIRE_DOUBLE),
    COUNT("alternative_count", RC_WIRE_INT16, 0, RC_MAX_CONFIGURATIONS),
    ARRAY("alternative_configuration", RC_WIRE_INT16, "alternative_count"),
    ARRAY("alternative_visits", RC_WIRE_INT64, "alternative_count"),
    ARRAY("alternative_value", RC_WIRE_DOUBLE, "alternative_count"),
    ARRAY("alternative_continuation_risk", RC_WIRE_DOUBLE, "alternative_count"),
    ARRAY("alternative_continuation_success", RC_WIRE_DOUBLE, "alternative_count"),
    ARRAY("alternative_exact", RC_WIRE_INT16, "alternative_count"),
    SCALAR("status_code", RC_WIRE_INT32),
    STRING("status_text", RC_WIRE_TEXT_MAX),
};

static const rc_wire_field_t status_fields[] = {
    SCALAR("timestamp_us", RC_WIRE_INT64),
    SCALAR("alive", RC_WIRE_BOOLEAN),
    SCALAR("instance", RC_WIRE_INT64),
    SCALAR("accepted", RC_WIRE_INT64),
    SCALAR("rejected", RC_WIRE_INT64),
    SCALAR("mission_known", RC_WIRE_BOOLEAN),
    STRING("mission_id", RC_MISSION_ID_MAX),
    SCALAR("mission_session", RC_WIRE_INT64),
    SCALAR("mission_steps", RC_WIRE_INT32),
    SCALAR("last_sequence", RC_WIRE_INT64),
    SCALAR("restored", RC_WIRE_BOOLEAN),
    SCALAR("health_received", RC_WIRE_INT64),
    SCALAR("rejected_malformed", RC_WIRE_INT64),
    SCALAR("rejected_no_mission", RC_WIRE_INT64),
    SCALAR("rejected_wrong_mission", RC_WIRE_INT64),
    SCALAR("rejected_old_sequence", RC_WIRE_INT64),
    SCALAR("rejected_step_backwards", RC_WIRE_INT64),
    SCALAR("rejected_other_system", RC_WIRE_INT64),
    SCALAR("rejected_invalid", RC_WIRE_INT64),
    SCALAR("stale", RC_WIRE_INT64),
    SCALAR("superseded", RC_WIRE_INT64),
    SCALAR("missing", RC_WIRE_INT64),
    SCALAR("queued", RC_WIRE_INT32),
    SCALAR("planning", RC_WIRE_BOOLEAN),
    SCALAR("missions_received", RC_WIRE_INT64),
    SCALAR("rejected_mission_unauthorized", RC_WIRE_INT64),
    SCALAR("rejected_mission_invalid", RC_WIRE_INT64),
    SCALAR("decisions", RC_WIRE_INT64),
    SCALAR("planned", RC_WIRE_INT64),
    SCALAR("fallbacks", RC_WIRE_INT64),
    SCALAR("deadline_overruns", RC_WIRE_INT64),
    SCALAR("last_latency_ms", RC_WIRE_DOUBLE),
    SCALAR("max_latency_ms", RC_WIRE_DOUBLE),
    SCALAR("last_estimate_age_ms", RC_WIRE_DOUBLE),
    SCALAR("max_estimate_age_ms", RC_WIRE_DOUBLE),
    STRING("last_error", RC_WIRE_TEXT_MAX),
};

static const rc_wire_field_t advice_fields[] = {
    SCALAR("timestamp_us", RC_WIRE_INT64),
    STRING("mission_id", RC_MISSION_ID_MAX),
    SCALAR("step", RC_WIRE_INT32),
    SCALAR("health_sequence", RC_WIRE_INT64),
    SCALAR("system_fingerprint", RC_WIRE_INT64),
    SCALAR("reached", RC_WIRE_BOOLEAN),
    SCALAR("success_before", RC_WIRE_DOUBLE),
    SCALAR("success", RC_WIRE_DOUBLE),
    SCALAR("lowered_m", RC_WIRE_DOUBLE),
    SCALAR("given_up_m", RC_WIRE_DOUBLE),
    SCALAR("added_steps", RC_WIRE_INT32),
    SCALAR("changed_steps", RC_WIRE_INT32),
    COUNT("speed_count", RC_WIRE_INT32, 1, RC_MAX_STEPS),
    ARRAY("speed_mps", RC_WIRE_DOUBLE, "speed_count"),
    ARRAY("plan_configuration", RC_WIRE_INT16, "speed_count"),
    ARRAY("plan_risk", RC_WIRE_DOUBLE, "speed_count"),
    SCALAR("advice_s", RC_WIRE_DOUBLE),
};

#define TYPE(lcm_name, hash_fn, table)                                                       \
  {.name = lcm_name, .hash = hash_fn, .field = table, .fields = sizeof table / sizeof table[0]}

const rc_wire_type_t rc_wire_health_estimate =
    TYPE("reconf.health_estimate_t", health_hash, health_fields);
const rc_wire_type_t rc_wire_mission = TYPE("reconf.mission_t", mission_hash, mission_fields);
const rc_wire_type_t rc_wire_decision = TYPE("reconf.decision_t", decision_hash, decision_fields);
const rc_wire_type_t rc_wire_status = TYPE("reconf.status_t", status_hash, status_fields);
const rc_wire_type_t rc_wire_advice = TYPE("reconf.advice_t", advice_hash, advice_fields);

/* ---- the check -------------------------------------------------------- */

static rc_status_t fail(char *why, size_t why_size, const rc_wire_type_t *type, const char *fmt,
                        ...) {
  if (why != NULL && why_size > 0) {
    int n = snprintf(why, why_size, "%s: ", type->name);
    if (n < 0 || (size_t)n >= why_size) {
      return RC_E_INVALID_ARG;
    }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why + n, why_size - (size_t)n, fmt, ap);
    va_end(ap);
  }
  return RC_E_INVALID_ARG;
}

int rc_wire_field_index(const rc_wire_type_t *type, const char *name) {
  if (type == NULL || name == NULL) {
    return -1;
  }
  for (size_t i = 0; i < type->fields; i++) {
    if (strcmp(type->field[i].name, name) == 0) {
      return (int)i;
    }
  }
  return -1;
}

static size_t kind_bytes(rc_wire_kind_t kind) {
  switch (kind) {
  case RC_WIRE_INT8:
  case RC_WIRE_BOOLEAN:
    return 1;
  case RC_WIRE_INT16:
    return 2;
  case RC_WIRE_INT32:
  case RC_WIRE_STRING: /* its length */
    return 4;
  case RC_WIRE_INT64:
  case RC_WIRE_DOUBLE:
    return 8;
  }
  return 0;
}

static const char *kind_name(rc_wire_kind_t kind) {
  static const char *const names[] = {"int8_t", "int16_t", "int32_t", "int64_t",
                                      "double", "boolean", "string"};
  return (size_t)kind < sizeof names / sizeof names[0] ? names[kind] : "?";
}

/* Big-endian two's complement of `n` bytes (n <= 8). */
static int64_t read_be(const unsigned char *p, size_t n) {
  uint64_t u = 0;
  for (size_t i = 0; i < n; i++) {
    u = u << 8 | p[i];
  }
  if (n < 8 && (u >> (8 * n - 1)) & 1u) {
    u |= ~(uint64_t)0 << (8 * n); /* sign-extend */
  }
  return u <= INT64_MAX ? (int64_t)u : -(int64_t)(~u) - 1;
}

rc_status_t rc_wire_check(const rc_wire_type_t *type, const void *data, size_t size,
                          const rc_wire_override_t *overrides, size_t override_count,
                          rc_wire_values_t *values, char *why, size_t why_size) {
  if (type == NULL || type->fields > RC_WIRE_MAX_FIELDS || (data == NULL && size > 0) ||
      (overrides == NULL && override_count > 0)) {
    return RC_E_INVALID_ARG;
  }
  if (size > RC_WIRE_MAX_BYTES) {
    return fail(why, why_size, type, "%zu bytes: larger than any message", size);
  }
  const unsigned char *p = data;
  const uint64_t hash = (uint64_t)type->hash();
  if (size < 8 || (uint64_t)read_be(p, 8) != hash) {
    return fail(why, why_size, type,
                "not a %s (wrong LCM type hash or shorter than one: %zu bytes)", type->name,
                size);
  }
  rc_wire_values_t local;
  rc_wire_values_t *v = values != NULL ? values : &local;
  memset(v, 0, sizeof *v);
  size_t at = 8;
  for (size_t i = 0; i < type->fields; i++) {
    const rc_wire_field_t *f = &type->field[i];
    const size_t esize = kind_bytes(f->kind);
    /* the element count: the product of the (bounded, checked) dimensions */
    uint64_t count = 1;
    for (int k = 0; k < 2 && f->dim[k] != NULL; k++) {
      const int d = rc_wire_field_index(type, f->dim[k]);
      if (d < 0 || (size_t)d >= i || !type->field[d].bounded || v->value[d] < 0) {
        return fail(why, why_size, type, "%s: bad layout (dimension %s)", f->name, f->dim[k]);
      }
      count *= (uint64_t)v->value[d]; /* each <= INT32_MAX, two at most: no overflow */
    }
    const size_t left = size - at;
    if (f->kind != RC_WIRE_STRING) {
      if (count > left / esize) {
        if (f->dim[0] == NULL) {
          return fail(why, why_size, type, "truncated: %zu bytes end inside %s (%s)", size,
                      f->name, kind_name(f->kind));
        }
        return fail(why, why_size, type,
                    "truncated: %s needs %llu x %zu bytes, %zu are left of %zu", f->name,
                    (unsigned long long)count, esize, left, size);
      }
      if (f->dim[0] == NULL) {
        const int64_t x = f->kind == RC_WIRE_DOUBLE ? 0 : read_be(p + at, esize);
        if (f->kind == RC_WIRE_BOOLEAN && x != 0 && x != 1) {
          return fail(why, why_size, type, "%s = %lld: a boolean must be 0 or 1", f->name,
                      (long long)x);
        }
        if (f->bounded) {
          int64_t max = f->max;
          for (size_t o = 0; o < override_count; o++) {
            if (overrides[o].name != NULL && strcmp(overrides[o].name, f->name) == 0 &&
                overrides[o].max < max) {
              max = overrides[o].max;
            }
          }
          if (x < f->min || x > max) {
            return fail(why, why_size, type, "%s %lld outside %lld..%lld", f->name,
                        (long long)x, (long long)f->min, (long long)max);
          }
        }
        if (f->zero_or != NULL) {
          const int o = rc_wire_field_index(type, f->zero_or);
          if (o < 0 || (size_t)o >= i) {
            return fail(why, why_size, type, "%s: bad layout (%s)", f->name, f->zero_or);
          }
          if (x != 0 && x != v->value[o]) {
            return fail(why, why_size, type, "%s %lld: must be 0 or %s %lld", f->name,
                        (long long)x, f->zero_or, (long long)v->value[o]);
          }
        }
        v->value[i] = x;
      } else if (f->kind == RC_WIRE_BOOLEAN) {
        for (uint64_t e = 0; e < count; e++) {
          if (p[at + e] > 1) {
            return fail(why, why_size, type, "%s[%llu] = %d: a boolean must be 0 or 1", f->name,
                        (unsigned long long)e, p[at + e]);
          }
        }
      }
      at += (size_t)count * esize;
      continue;
    }
    /* strings, one after the other */
    for (uint64_t e = 0; e < count; e++) {
      char label[96];
      if (f->dim[0] != NULL) {
        snprintf(label, sizeof label, "%s[%llu]", f->name, (unsigned long long)e);
      } else {
        snprintf(label, sizeof label, "%s", f->name);
      }
      if (size - at < 4) {
        return fail(why, why_size, type, "truncated: %zu bytes end inside %s's length", size,
                    label);
      }
      const int64_t len = read_be(p + at, 4);
      at += 4;
      if (len < 1 || len > f->max) {
        return fail(why, why_size, type,
                    "%s: length %lld outside 1..%lld bytes (the NUL included)", label,
                    (long long)len, (long long)f->max);
      }
      if ((size_t)len > size - at) {
        return fail(why, why_size, type,
                    "truncated: %s: length %lld, but only %zu bytes are left", label,
                    (long long)len, size - at);
      }
      const unsigned char *s = p + at;
      if (s[len - 1] != '\0' || memchr(s, '\0', (size_t)len - 1) != NULL) {
        return fail(why, why_size, type,
                    "%s: not one NUL-terminated string of %lld bytes (NUL missing or inside)",
                    label, (long long)len);
      }
      at += (size_t)len;
    }
  }
  if (at != size) {
    return fail(why, why_size, type, "trailing bytes: %zu after the last field (%s), %zu in all",
                size - at, type->field[type->fields - 1].name, size);
  }
  return RC_OK;
}
