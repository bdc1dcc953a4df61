/* The reconf channels as JSON topics (topics_json.h). The JSON Schemas are
 * python/reconf/topics/<name>.json, embedded by the build as
 * topic_schemas.h (apps/CMakeLists.txt); the keys written here are their
 * properties, which tests/python/test_mcap.py checks both ways. */
#include "topics_json.h"

#include <ctype.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/kind.h"
#include "reconf/messages.h"
#include "topic_schemas.h" /* generated: topic_schema_<name>[], NUL-terminated */

static const struct {
  const char *name;
  const char *topic;
  const char *schema;
  size_t size;
} topic_table[TOPIC_COUNT] = {
    [TOPIC_MISSION] = {"mission", "/reconf/mission", topic_schema_mission,
                       sizeof topic_schema_mission - 1},
    [TOPIC_HEALTH] = {"health", "/reconf/health", topic_schema_health,
                      sizeof topic_schema_health - 1},
    [TOPIC_DECISION] = {"decision", "/reconf/decision", topic_schema_decision,
                        sizeof topic_schema_decision - 1},
    [TOPIC_STATUS] = {"status", "/reconf/status", topic_schema_status,
                      sizeof topic_schema_status - 1},
    [TOPIC_ADVICE] = {"advice", "/reconf/advice", topic_schema_advice,
                      sizeof topic_schema_advice - 1},
};

const char *topics_name(topic_t t) { return topic_table[t].name; }
const char *topics_topic(topic_t t) { return topic_table[t].topic; }
const char *topics_schema(topic_t t, size_t *size) {
  *size = topic_table[t].size;
  return topic_table[t].schema;
}

int topics_of_channel(const char *channel, const char *decision_channel) {
  if (strcmp(channel, decision_channel) == 0) {
    return TOPIC_DECISION;
  }
  if (strncmp(channel, "RECONF_", 7) != 0) {
    return -1;
  }
  for (int t = 0; t < TOPIC_COUNT; t++) {
    const char *name = topic_table[t].name;
    const char *c = channel + 7;
    while (*name != '\0' && *c == toupper((unsigned char)*name)) {
      name++;
      c++;
    }
    /* the decision's topic comes from decision_channel only */
    if (*name == '\0' && *c == '\0' && t != TOPIC_DECISION) {
      return t;
    }
  }
  return -1;
}

/* ---- writing JSON ---- */

static void json_raw(json_t *j, const char *fmt, ...) {
  if (j->overflow) {
    return;
  }
  va_list ap;
  va_start(ap, fmt);
  const int n = vsnprintf(j->b + j->n, j->cap - j->n, fmt, ap);
  va_end(ap);
  if (n < 0 || (size_t)n >= j->cap - j->n) {
    j->overflow = 1;
    return;
  }
  j->n += (size_t)n;
}

/* A comma unless a container was just opened. */
static void json_sep(json_t *j) {
  if (j->n > 0 && j->b[j->n - 1] != '{' && j->b[j->n - 1] != '[') {
    json_raw(j, ",");
  }
}

/* The length of the well-formed UTF-8 sequence at p (1..4), or minus the
 * length of its maximal ill-formed prefix (at least 1 byte): the Unicode
 * Standard's ranges for each lead byte (Table 3-7), as Python's
 * bytes.decode("utf-8", "replace") reads them, which lcm-gen's Python
 * decoders use, so that C and the bridge agree on any bytes. */
static int utf8_sequence(const unsigned char *p) {
  int need;
  unsigned char lo = 0x80, hi = 0xBF; /* the second byte's range */
  if (p[0] < 0x80) {
    return 1;
  } else if (p[0] >= 0xC2 && p[0] <= 0xDF) {
    need = 1;
  } else if (p[0] >= 0xE0 && p[0] <= 0xEF) {
    need = 2;
    lo = p[0] == 0xE0 ? 0xA0 : 0x80;
    hi = p[0] == 0xED ? 0x9F : 0xBF;
  } else if (p[0] >= 0xF0 && p[0] <= 0xF4) {
    need = 3;
    lo = p[0] == 0xF0 ? 0x90 : 0x80;
    hi = p[0] == 0xF4 ? 0x8F : 0xBF;
  } else {
    return -1;
  }
  for (int k = 1; k <= need; k++) {
    const unsigned char min = k == 1 ? lo : 0x80, max = k == 1 ? hi : 0xBF;
    if (p[k] < min || p[k] > max) { /* the NUL at the end stops here too */
      return -k;
    }
  }
  return need + 1;
}

/* A JSON string: quote, backslash and control characters escaped, an
 * ill-formed UTF-8 subsequence replaced by U+FFFD. */
static void json_string(json_t *j, const char *s) {
  json_raw(j, "\"");
  for (const unsigned char *p = (const unsigned char *)s; *p != '\0';) {
    const int n = utf8_sequence(p);
    if (n < 0) {
      json_raw(j, "\\ufffd");
      p += -n;
    } else if (*p == '"' || *p == '\\') {
      json_raw(j, "\\%c", *p++);
    } else if (*p < 0x20) {
      json_raw(j, "\\u%04x", *p++);
    } else {
      json_raw(j, "%.*s", n, (const char *)p);
      p += n;
    }
  }
  json_raw(j, "\"");
}

static void json_key(json_t *j, const char *key) {
  json_sep(j);
  json_string(j, key);
  json_raw(j, ":");
}

static void json_number(json_t *j, double v) {
  if (isfinite(v)) {
    json_raw(j, "%.17g", v);
  } else {
    json_raw(j, "null");
  }
}

static void key_int(json_t *j, const char *key, int64_t v) {
  json_key(j, key);
  json_raw(j, "%" PRId64, v);
}
static void key_num(json_t *j, const char *key, double v) {
  json_key(j, key);
  json_number(j, v);
}
static void key_str(json_t *j, const char *key, const char *s) {
  json_key(j, key);
  json_string(j, s != NULL ? s : "");
}
static void key_bool(json_t *j, const char *key, int v) {
  json_key(j, key);
  json_raw(j, v ? "true" : "false");
}
static void key_fingerprint(json_t *j, const char *key, int64_t v) {
  json_key(j, key);
  json_raw(j, "\"%016" PRIx64 "\"", (uint64_t)v);
}

/* Arrays of the lcm-gen element types. */
#define KEY_ARRAY(fn, type, fmt_expr)                                   \
  static void fn(json_t *j, const char *key, const type *v, int64_t n) { \
    json_key(j, key);                                                   \
    json_raw(j, "[");                                                   \
    for (int64_t i = 0; i < n; i++) {                                   \
      json_sep(j);                                                      \
      fmt_expr;                                                         \
    }                                                                   \
    json_raw(j, "]");                                                   \
  }
KEY_ARRAY(key_nums, double, json_number(j, v[i]))
KEY_ARRAY(key_i8s, int8_t, json_raw(j, "%d", v[i]))
KEY_ARRAY(key_i16s, int16_t, json_raw(j, "%d", v[i]))
KEY_ARRAY(key_i64s, int64_t, json_raw(j, "%" PRId64, v[i]))

/* ---- the messages ---- */

/* A key named after its field of the message `m`, so that each name is
 * written once. */
#define INT(field) key_int(j, #field, m->field)
#define NUM(field) key_num(j, #field, m->field)
#define STR(field) key_str(j, #field, m->field)
#define BOOL(field) key_bool(j, #field, m->field)
#define FINGERPRINT(field) key_fingerprint(j, #field, m->field)
#define ARRAY(fn, field, count) fn(j, #field, m->field, count)

static void mission_json(json_t *j, const reconf_mission_t *m) {
  INT(timestamp_us);
  STR(mission_id);
  INT(total_steps);
  INT(first_step);
  INT(speed_count);
  ARRAY(key_nums, speed_mps, m->speed_count);
  INT(speed_sd_count);
  ARRAY(key_nums, speed_sd_mps, m->speed_sd_count);
  INT(sea_state_count);
  ARRAY(key_nums, sea_state_weight, m->sea_state_count);
  ARRAY(key_nums, sea_state_speed_factor, m->sea_state_count);
}

static void decision_json(json_t *j, const reconf_decision_t *m) {
  INT(timestamp_us);
  STR(mission_id);
  INT(step);
  INT(health_sequence);
  FINGERPRINT(system_fingerprint);
  INT(configuration);
  STR(configuration_name);
  INT(unit_count);
  ARRAY(key_i8s, unit_on, m->unit_count);
  NUM(predicted_risk);
  INT(plan_steps);
  ARRAY(key_i16s, plan_configuration, m->plan_steps);
  ARRAY(key_nums, plan_risk, m->plan_steps);
  INT(iterations);
  INT(nodes);
  INT(arena_bytes);
  NUM(decision_s);
  const int64_t n = m->alternative_count;
  INT(alternative_count);
  ARRAY(key_i16s, alternative_configuration, n);
  ARRAY(key_i64s, alternative_visits, n);
  ARRAY(key_nums, alternative_value, n);
  ARRAY(key_nums, alternative_continuation_risk, n);
  ARRAY(key_nums, alternative_continuation_success, n);
  ARRAY(key_i16s, alternative_exact, n);
  INT(status_code);
  STR(status_text);
}

static void status_json(json_t *j, const reconf_status_t *m) {
  INT(timestamp_us);
  BOOL(alive);
  INT(instance);
  INT(accepted);
  INT(rejected);
  BOOL(mission_known);
  STR(mission_id);
  INT(mission_session);
  INT(mission_steps);
  INT(last_sequence);
  BOOL(restored);
  INT(health_received);
  INT(rejected_malformed);
  INT(rejected_no_mission);
  INT(rejected_wrong_mission);
  INT(rejected_old_sequence);
  INT(rejected_step_backwards);
  INT(rejected_other_system);
  INT(rejected_invalid);
  INT(stale);
  INT(superseded);
  INT(missing);
  INT(queued);
  BOOL(planning);
  INT(missions_received);
  INT(rejected_mission_unauthorized);
  INT(rejected_mission_invalid);
  INT(decisions);
  INT(planned);
  INT(fallbacks);
  INT(deadline_overruns);
  NUM(last_latency_ms);
  NUM(max_latency_ms);
  NUM(last_estimate_age_ms);
  NUM(max_estimate_age_ms);
  STR(last_error);
}

static void advice_json(json_t *j, const reconf_advice_t *m) {
  INT(timestamp_us);
  STR(mission_id);
  INT(step);
  INT(health_sequence);
  FINGERPRINT(system_fingerprint);
  BOOL(reached);
  NUM(success_before);
  NUM(success);
  NUM(lowered_m);
  NUM(given_up_m);
  INT(added_steps);
  INT(changed_steps);
  INT(speed_count);
  ARRAY(key_nums, speed_mps, m->speed_count);
  ARRAY(key_i16s, plan_configuration, m->speed_count);
  ARRAY(key_nums, plan_risk, m->speed_count);
  NUM(advice_s);
}

/* By value, then by weight: a total order, so that the running sums are
 * those of the Python bridge's sorted() whatever qsort does with ties. */
static int compare_pairs(const void *a, const void *b) {
  const double *x = a, *y = b;
  for (int k = 0; k < 2; k++) {
    if (x[k] != y[k]) {
      return x[k] < y[k] ? -1 : 1;
    }
  }
  return 0;
}

/* The quartiles of sorted pairs whose weights sum to `total` (> 0), by
 * linear interpolation between the particles' positions p_i (topics_json.h);
 * the Python converter (reconf.topics) does the same operations in the same
 * order, so that both give the same bits. */
static void interpolate_quartiles(const double *pairs, size_t n, double total, const double q[3],
                                  double out[3]) {
  const double x_last = pairs[2 * (n - 1)];
  const double w0 = pairs[1] / total;
  const double span = 1.0 - w0 / 2.0 - pairs[2 * (n - 1) + 1] / total / 2.0;
  int k = 0;
  if (n > 1 && span > 0.0) {
    double cum = 0.0, p_prev = 0.0, x_prev = pairs[0];
    for (size_t i = 0; i < n && k < 3; i++) {
      const double wi = pairs[2 * i + 1] / total, x = pairs[2 * i];
      cum += wi;
      const double p = (cum - wi / 2.0 - w0 / 2.0) / span;
      /* q > p_prev here (smaller ones were placed before), so p > p_prev */
      for (; k < 3 && q[k] <= p; k++) {
        out[k] = i == 0 ? x : x_prev + (q[k] - p_prev) * (x - x_prev) / (p - p_prev);
      }
      p_prev = p;
      x_prev = x;
    }
  }
  for (; k < 3; k++) { /* one particle, no span, or rounding left p below q */
    out[k] = x_last;
  }
}

void topics_weighted_quartiles(double *pairs, size_t n, double out[3]) {
  static const double q[3] = {0.25, 0.5, 0.75};
  for (int k = 0; k < 3; k++) {
    out[k] = NAN;
  }
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(pairs[2 * i]) || !isfinite(pairs[2 * i + 1]) || pairs[2 * i + 1] < 0.0) {
      return;
    }
  }
  qsort(pairs, n, 2 * sizeof(double), compare_pairs);
  double total = 0.0;
  for (size_t i = 0; i < n; i++) {
    total += pairs[2 * i + 1];
  }
  if (!(total > 0.0) || !isfinite(total)) {
    return;
  }
  interpolate_quartiles(pairs, n, total, q, out);
}

/* Where state dimension `dim` of `sys` measures wear, its new and failed
 * values (kind.h's wear_range); 0 when it does not. */
static int dim_wear_range(const rc_system_t *sys, size_t dim, double *new_value,
                          double *failed_value) {
  for (size_t u = 0; u < sys->units; u++) {
    const rc_kind_t *kind = rc_system_unit_kind(sys, u);
    const size_t first = sys->unit[u].state_dim;
    if (dim >= first && dim < first + kind->states) {
      return kind->wear_range != NULL &&
             kind->wear_range(&sys->unit[u].model, dim - first, new_value, failed_value);
    }
  }
  return 0;
}

static void health_json(json_t *j, const reconf_health_estimate_t *m, const rc_system_t *sys,
                        double *pairs) {
  INT(timestamp_us);
  INT(sequence);
  STR(mission_id);
  INT(step);
  FINGERPRINT(system_fingerprint);
  INT(particle_count);
  INT(state_dim);
  INT(param_dim);
  INT(weight_count);
  const int labelled = sys != NULL &&
                       (uint64_t)m->system_fingerprint == rc_system_fingerprint(sys) &&
                       (size_t)m->state_dim == sys->state_dim;
  json_key(j, "state_quartiles");
  json_raw(j, "[");
  const size_t n = (size_t)m->particle_count;
  for (int32_t d = 0; d < m->state_dim; d++) {
    for (size_t i = 0; i < n; i++) {
      pairs[2 * i] = m->states[d][i];
      pairs[2 * i + 1] = m->weight_count > 0 ? m->weights[i] : 1.0;
    }
    double out[3];
    topics_weighted_quartiles(pairs, n, out);
    json_sep(j);
    json_raw(j, "{");
    key_int(j, "dim", d);
    double new_value = 0.0, failed_value = 0.0;
    if (labelled) {
      char label[64];
      key_str(j, "label", rc_system_dim_label(sys, 1, (size_t)d, label, sizeof label));
      if (dim_wear_range(sys, (size_t)d, &new_value, &failed_value)) {
        key_num(j, "new_value", new_value);
        key_num(j, "failed_value", failed_value);
      }
    }
    key_num(j, "q25", out[0]);
    key_num(j, "median", out[1]);
    key_num(j, "q75", out[2]);
    json_raw(j, "}");
  }
  json_raw(j, "]");
}

/* Decode with the type's bounded decoder, write, clean up. */
#define CONVERT(type, decode_call, write_call)       \
  do {                                               \
    type m;                                          \
    if ((decode_call) != RC_OK) {                    \
      return -1;                                     \
    }                                                \
    write_call;                                      \
    type##_decode_cleanup(&m);                       \
  } while (0)

int topics_to_json(topic_t t, const void *data, size_t size, const rc_system_t *sys,
                   topics_scratch_t *scratch, char *why, size_t why_size) {
  json_t *j = &scratch->json;
  j->n = 0;
  j->overflow = 0;
  json_raw(j, "{");
  switch (t) {
  case TOPIC_MISSION:
    CONVERT(reconf_mission_t, rc_message_mission_decode(data, size, &m, why, why_size),
            mission_json(j, &m));
    break;
  case TOPIC_HEALTH:
    CONVERT(reconf_health_estimate_t,
            rc_message_health_decode(data, size, scratch->pairs_cap, &m, why, why_size),
            health_json(j, &m, sys, scratch->pairs));
    break;
  case TOPIC_DECISION:
    CONVERT(reconf_decision_t, rc_message_decision_decode(data, size, &m, why, why_size),
            decision_json(j, &m));
    break;
  case TOPIC_STATUS:
    CONVERT(reconf_status_t, rc_message_status_decode(data, size, &m, why, why_size),
            status_json(j, &m));
    break;
  case TOPIC_ADVICE:
    CONVERT(reconf_advice_t, rc_message_advice_decode(data, size, &m, why, why_size),
            advice_json(j, &m));
    break;
  default:
    snprintf(why, why_size, "no topic %d", (int)t);
    return -1;
  }
  json_raw(j, "}");
  if (j->overflow) {
    snprintf(why, why_size, "its JSON is longer than %zu bytes", j->cap);
    return -1;
  }
  return 0;
}
