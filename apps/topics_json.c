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

static void mission_json(json_t *j, const reconf_mission_t *m) {
  key_int(j, "timestamp_us", m->timestamp_us);
  key_str(j, "mission_id", m->mission_id);
  key_int(j, "total_steps", m->total_steps);
  key_int(j, "first_step", m->first_step);
  key_int(j, "speed_count", m->speed_count);
  key_nums(j, "speed_mps", m->speed_mps, m->speed_count);
  key_int(j, "speed_sd_count", m->speed_sd_count);
  key_nums(j, "speed_sd_mps", m->speed_sd_mps, m->speed_sd_count);
  key_int(j, "sea_state_count", m->sea_state_count);
  key_nums(j, "sea_state_weight", m->sea_state_weight, m->sea_state_count);
  key_nums(j, "sea_state_speed_factor", m->sea_state_speed_factor, m->sea_state_count);
}

static void decision_json(json_t *j, const reconf_decision_t *d) {
  key_int(j, "timestamp_us", d->timestamp_us);
  key_str(j, "mission_id", d->mission_id);
  key_int(j, "step", d->step);
  key_int(j, "health_sequence", d->health_sequence);
  key_fingerprint(j, "system_fingerprint", d->system_fingerprint);
  key_int(j, "configuration", d->configuration);
  key_str(j, "configuration_name", d->configuration_name);
  key_int(j, "unit_count", d->unit_count);
  key_i8s(j, "unit_on", d->unit_on, d->unit_count);
  key_num(j, "predicted_risk", d->predicted_risk);
  key_int(j, "plan_steps", d->plan_steps);
  key_i16s(j, "plan_configuration", d->plan_configuration, d->plan_steps);
  key_nums(j, "plan_risk", d->plan_risk, d->plan_steps);
  key_int(j, "iterations", d->iterations);
  key_int(j, "nodes", d->nodes);
  key_int(j, "arena_bytes", d->arena_bytes);
  key_num(j, "decision_s", d->decision_s);
  const int64_t n = d->alternative_count;
  key_int(j, "alternative_count", n);
  key_i16s(j, "alternative_configuration", d->alternative_configuration, n);
  key_i64s(j, "alternative_visits", d->alternative_visits, n);
  key_nums(j, "alternative_value", d->alternative_value, n);
  key_nums(j, "alternative_continuation_risk", d->alternative_continuation_risk, n);
  key_nums(j, "alternative_continuation_success", d->alternative_continuation_success, n);
  key_i16s(j, "alternative_exact", d->alternative_exact, n);
  key_int(j, "status_code", d->status_code);
  key_str(j, "status_text", d->status_text);
}

static void status_json(json_t *j, const reconf_status_t *s) {
  key_int(j, "timestamp_us", s->timestamp_us);
  key_bool(j, "alive", s->alive);
  key_int(j, "instance", s->instance);
  key_int(j, "accepted", s->accepted);
  key_int(j, "rejected", s->rejected);
  key_bool(j, "mission_known", s->mission_known);
  key_str(j, "mission_id", s->mission_id);
  key_int(j, "mission_session", s->mission_session);
  key_int(j, "mission_steps", s->mission_steps);
  key_int(j, "last_sequence", s->last_sequence);
  key_bool(j, "restored", s->restored);
  key_int(j, "health_received", s->health_received);
  key_int(j, "rejected_malformed", s->rejected_malformed);
  key_int(j, "rejected_no_mission", s->rejected_no_mission);
  key_int(j, "rejected_wrong_mission", s->rejected_wrong_mission);
  key_int(j, "rejected_old_sequence", s->rejected_old_sequence);
  key_int(j, "rejected_step_backwards", s->rejected_step_backwards);
  key_int(j, "rejected_other_system", s->rejected_other_system);
  key_int(j, "rejected_invalid", s->rejected_invalid);
  key_int(j, "stale", s->stale);
  key_int(j, "superseded", s->superseded);
  key_int(j, "missing", s->missing);
  key_int(j, "queued", s->queued);
  key_bool(j, "planning", s->planning);
  key_int(j, "missions_received", s->missions_received);
  key_int(j, "rejected_mission_unauthorized", s->rejected_mission_unauthorized);
  key_int(j, "rejected_mission_invalid", s->rejected_mission_invalid);
  key_int(j, "decisions", s->decisions);
  key_int(j, "planned", s->planned);
  key_int(j, "fallbacks", s->fallbacks);
  key_int(j, "deadline_overruns", s->deadline_overruns);
  key_num(j, "last_latency_ms", s->last_latency_ms);
  key_num(j, "max_latency_ms", s->max_latency_ms);
  key_num(j, "last_estimate_age_ms", s->last_estimate_age_ms);
  key_num(j, "max_estimate_age_ms", s->max_estimate_age_ms);
  key_str(j, "last_error", s->last_error);
}

static void advice_json(json_t *j, const reconf_advice_t *a) {
  key_int(j, "timestamp_us", a->timestamp_us);
  key_str(j, "mission_id", a->mission_id);
  key_int(j, "step", a->step);
  key_int(j, "health_sequence", a->health_sequence);
  key_fingerprint(j, "system_fingerprint", a->system_fingerprint);
  key_bool(j, "reached", a->reached);
  key_num(j, "success_before", a->success_before);
  key_num(j, "success", a->success);
  key_num(j, "lowered_m", a->lowered_m);
  key_num(j, "given_up_m", a->given_up_m);
  key_int(j, "added_steps", a->added_steps);
  key_int(j, "changed_steps", a->changed_steps);
  key_int(j, "speed_count", a->speed_count);
  key_nums(j, "speed_mps", a->speed_mps, a->speed_count);
  key_i16s(j, "plan_configuration", a->plan_configuration, a->speed_count);
  key_nums(j, "plan_risk", a->plan_risk, a->speed_count);
  key_num(j, "advice_s", a->advice_s);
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
  double sum = 0.0;
  int k = 0;
  for (size_t i = 0; i < n && k < 3; i++) {
    sum += pairs[2 * i + 1];
    while (k < 3 && sum >= q[k] * total) {
      out[k++] = pairs[2 * i];
    }
  }
  for (; k < 3; k++) { /* rounding left the running sum below the total */
    out[k] = pairs[2 * (n - 1)];
  }
}

static void health_json(json_t *j, const reconf_health_estimate_t *h, const rc_system_t *sys,
                        double *pairs) {
  key_int(j, "timestamp_us", h->timestamp_us);
  key_int(j, "sequence", h->sequence);
  key_str(j, "mission_id", h->mission_id);
  key_int(j, "step", h->step);
  key_fingerprint(j, "system_fingerprint", h->system_fingerprint);
  key_int(j, "particle_count", h->particle_count);
  key_int(j, "state_dim", h->state_dim);
  key_int(j, "param_dim", h->param_dim);
  key_int(j, "weight_count", h->weight_count);
  const int labelled = sys != NULL && (uint64_t)h->system_fingerprint == rc_system_fingerprint(sys) &&
                       (size_t)h->state_dim == sys->state_dim;
  json_key(j, "state_quartiles");
  json_raw(j, "[");
  const size_t n = (size_t)h->particle_count;
  for (int32_t d = 0; d < h->state_dim; d++) {
    for (size_t i = 0; i < n; i++) {
      pairs[2 * i] = h->states[d][i];
      pairs[2 * i + 1] = h->weight_count > 0 ? h->weights[i] : 1.0;
    }
    double out[3];
    topics_weighted_quartiles(pairs, n, out);
    json_sep(j);
    json_raw(j, "{");
    key_int(j, "dim", d);
    if (labelled) {
      char label[64];
      key_str(j, "label", rc_system_dim_label(sys, 1, (size_t)d, label, sizeof label));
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
