/* The wire check (reconf/wire.h) and the checked decoders of every message
 * type (reconf/messages.h): the layouts are the ones of lcmtypes/ (the .lcm files);
 * what lcm-gen encodes passes and decodes to the same message; the packets
 * that crash lcm-gen 1.3.1's decoders (a count of 0x10000000, a string
 * length of -1 or 0, an unterminated string), every truncation, trailing
 * bytes, a hostile count at every offset and random bodies behind a valid
 * type hash are refused with the field named, never reaching lcm-gen. Run
 * under ASan, any read past a packet fails the test. */
#include <limits.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "reconf/messages.h"
#include "reconf/reconf.h"
#include "reconf/wire.h"

/* ---- the layouts against lcmtypes/ (the .lcm files) --------------------------------- */

static const char *kind_names[] = {"int8_t", "int16_t", "int32_t", "int64_t",
                                   "double", "boolean", "string"};

/* The fields of one .lcm struct as "type name[d0][d1]" lines, comments and
 * blanks dropped. */
static int lcm_fields(const char *path, char lines[][128], int most) {
  FILE *f = fopen(path, "r");
  if (f == NULL) {
    fail_msg("cannot open %s", path);
  }
  char buf[512];
  int n = 0, inside = 0;
  while (fgets(buf, sizeof buf, f) != NULL) {
    char *c = strstr(buf, "//");
    if (c != NULL) {
      *c = '\0';
    }
    if (strchr(buf, '{') != NULL) {
      inside = 1;
      continue;
    }
    if (strchr(buf, '}') != NULL) {
      break;
    }
    char type[64], rest[63]; /* "type rest" fits a line of 128 */
    if (!inside || sscanf(buf, " %63s %62[^;];", type, rest) != 2) {
      continue;
    }
    char *w = rest, *o = rest; /* drop blanks inside "a [ b ]" */
    for (; *w; w++) {
      if (*w != ' ' && *w != '\t') {
        *o++ = *w;
      }
    }
    *o = '\0';
    assert_true(n < most);
    snprintf(lines[n++], 128, "%s %s", type, rest);
  }
  fclose(f);
  return n;
}

static void check_layout(const rc_wire_type_t *t, const char *file) {
  char path[1024];
  const char *here = __FILE__;
  const char *slash = strrchr(here, '/');
  assert_non_null(slash);
  snprintf(path, sizeof path, "%.*s/../lcmtypes/%s", (int)(slash - here), here, file);
  char lines[RC_WIRE_MAX_FIELDS + 8][128];
  const int n = lcm_fields(path, lines, RC_WIRE_MAX_FIELDS + 8);
  for (int i = 0; i < n || (size_t)i < t->fields; i++) {
    char mine[128] = "(none)";
    if ((size_t)i < t->fields) {
      const rc_wire_field_t *f = &t->field[i];
      int k = snprintf(mine, sizeof mine, "%s %s", kind_names[f->kind], f->name);
      for (int d = 0; d < 2 && f->dim[d] != NULL; d++) {
        k += snprintf(mine + k, sizeof mine - (size_t)k, "[%s]", f->dim[d]);
      }
    }
    const char *theirs = i < n ? lines[i] : "(none)";
    if (strcmp(mine, theirs) != 0) {
      fail_msg("%s field %d: lcmtypes/%s has '%s', lib/lcm/wire.c's layout '%s': update the "
               "layout",
               t->name, i, file, theirs, mine);
    }
  }
  assert_int_equal(n, (int)t->fields);
}

static void layouts_are_the_lcm_files(void **state) {
  (void)state;
  check_layout(&rc_wire_health_estimate, "reconf_health_estimate_t.lcm");
  check_layout(&rc_wire_mission, "reconf_mission_t.lcm");
  check_layout(&rc_wire_decision, "reconf_decision_t.lcm");
  check_layout(&rc_wire_status, "reconf_status_t.lcm");
  check_layout(&rc_wire_advice, "reconf_advice_t.lcm");
}

/* ---- sample messages ---------------------------------------------------- */

#define N 4
static double states_mem[2][N] = {{1e-6, 2e-6, 3e-6, 4e-6}, {0.1, 0.2, 0.3, 0.4}};
static double params_mem[1][N] = {{5, 6, 7, 8}};
static double weights_mem[N] = {1, 2, 3, 4};
static double speeds_mem[3] = {6.1, 4.2, 0.0};
static int8_t unit_on_mem[2] = {1, 0};
static int16_t plan_mem[3] = {2, 1, -1};
static double risk_mem[3] = {0.1, 0.2, -1};

typedef enum { HEALTH, MISSION, DECISION, STATUS, TYPES } which_t;

static const rc_wire_type_t *layout_of(which_t w) {
  const rc_wire_type_t *t[] = {&rc_wire_health_estimate, &rc_wire_mission, &rc_wire_decision,
                               &rc_wire_status};
  return t[w];
}

/* A good message of any layout, written from the layout alone: small
 * counts (0 or the referenced count for a zero_or field), "ab" for strings,
 * 1 for booleans and integers, 0.5 for doubles. Returns the byte count. */
static size_t layout_encode(const rc_wire_type_t *t, unsigned char *buf, size_t room) {
  int64_t val[RC_WIRE_MAX_FIELDS] = {0};
  size_t at = 0;
  const uint64_t hash = (uint64_t)t->hash();
  for (int b = 0; b < 8; b++) {
    buf[at++] = (unsigned char)(hash >> (56 - 8 * b));
  }
  static const size_t bytes[] = {1, 2, 4, 8, 8, 1, 0};
  for (size_t i = 0; i < t->fields; i++) {
    const rc_wire_field_t *f = &t->field[i];
    size_t count = 1;
    for (int d = 0; d < 2 && f->dim[d] != NULL; d++) {
      count *= (size_t)val[rc_wire_field_index(t, f->dim[d])];
    }
    for (size_t e = 0; e < count; e++) {
      assert_true(at + 16 < room);
      if (f->kind == RC_WIRE_STRING) {
        const char *text = f->max >= 3 ? "ab" : "";
        const uint32_t len = (uint32_t)strlen(text) + 1;
        for (int b = 0; b < 4; b++) {
          buf[at++] = (unsigned char)(len >> (24 - 8 * b));
        }
        memcpy(buf + at, text, len);
        at += len;
        continue;
      }
      uint64_t x = 1;
      if (f->kind == RC_WIRE_DOUBLE) {
        const double half = 0.5;
        memcpy(&x, &half, 8);
      } else if (f->bounded) {
        int64_t c = f->zero_or != NULL ? val[rc_wire_field_index(t, f->zero_or)] : 2;
        c = c < f->min ? f->min : c > f->max ? f->max : c;
        val[i] = c;
        x = (uint64_t)c;
      }
      for (size_t b = 0; b < bytes[f->kind]; b++) {
        buf[at++] = (unsigned char)(x >> (8 * (bytes[f->kind] - 1 - b)));
      }
    }
  }
  return at;
}

/* Encode a good message of type w into a malloc'ed buffer. */
static unsigned char *encode(which_t w, int *size) {
  unsigned char *buf = NULL;
  if (w == HEALTH) {
    double *s[2] = {states_mem[0], states_mem[1]}, *p[1] = {params_mem[0]};
    reconf_health_estimate_t m = {.timestamp_us = 5, .sequence = 7, .mission_id = "m1",
                                  .step = 3, .system_fingerprint = 99, .particle_count = N,
                                  .state_dim = 2, .param_dim = 1, .states = s, .params = p,
                                  .weight_count = N, .weights = weights_mem};
    *size = reconf_health_estimate_t_encoded_size(&m);
    buf = malloc((size_t)*size);
    assert_int_equal(reconf_health_estimate_t_encode(buf, 0, *size, &m), *size);
  } else if (w == MISSION) {
    reconf_mission_t m = {.timestamp_us = 5, .mission_id = "m1", .total_steps = 3,
                          .first_step = 0, .speed_count = 3, .speed_mps = speeds_mem};
    *size = reconf_mission_t_encoded_size(&m);
    buf = malloc((size_t)*size);
    assert_int_equal(reconf_mission_t_encode(buf, 0, *size, &m), *size);
  } else if (w == DECISION) {
    reconf_decision_t m = {.timestamp_us = 5, .mission_id = "m1", .step = 1,
                           .health_sequence = 7, .system_fingerprint = 99, .configuration = 2,
                           .configuration_name = "E1/M1", .unit_count = 2,
                           .unit_on = unit_on_mem, .predicted_risk = 0.1, .plan_steps = 3,
                           .plan_configuration = plan_mem, .plan_risk = risk_mem,
                           .iterations = 10, .nodes = 11, .arena_bytes = 12, .decision_s = 0.5,
                           .status_code = 0, .status_text = "planned"};
    *size = reconf_decision_t_encoded_size(&m);
    buf = malloc((size_t)*size);
    assert_int_equal(reconf_decision_t_encode(buf, 0, *size, &m), *size);
  } else { /* the status changes often: written from its layout */
    buf = malloc(4096);
    assert_non_null(buf);
    *size = (int)layout_encode(&rc_wire_status, buf, 4096);
  }
  assert_non_null(buf);
  return buf;
}

/* The checked decoder of type w: RC_OK or not; cleans up after itself. On
 * success the decoded message is re-encoded and must give the same bytes. */
static unsigned char again_buf[1 << 16];
#define REENCODE(type, m)                                                                    \
  do {                                                                                       \
    again = type##_encoded_size(&m);                                                         \
    assert_true(again > 0 && (size_t)again <= sizeof again_buf);                             \
    assert_int_equal(type##_encode(again_buf, 0, again, &m), again);                         \
    assert_int_equal(again, (int)size);                                                      \
    assert_memory_equal(again_buf, buf, size);                                               \
  } while (0)

static rc_status_t decode(which_t w, const unsigned char *buf, size_t size, char *why,
                          size_t why_size) {
  rc_status_t st;
  int again = -1;
  if (w == HEALTH) {
    reconf_health_estimate_t m;
    st = rc_message_health_decode(buf, size, 1000, &m, why, why_size);
    if (st == RC_OK) {
      REENCODE(reconf_health_estimate_t, m);
      reconf_health_estimate_t_decode_cleanup(&m);
    } else {
      assert_null(m.states);
      assert_null(m.mission_id);
    }
  } else if (w == MISSION) {
    reconf_mission_t m;
    st = rc_message_mission_decode(buf, size, &m, why, why_size);
    if (st == RC_OK) {
      REENCODE(reconf_mission_t, m);
      reconf_mission_t_decode_cleanup(&m);
    } else {
      assert_null(m.mission_id);
    }
  } else if (w == DECISION) {
    reconf_decision_t m;
    st = rc_message_decision_decode(buf, size, &m, why, why_size);
    if (st == RC_OK) {
      REENCODE(reconf_decision_t, m);
      reconf_decision_t_decode_cleanup(&m);
    } else {
      assert_null(m.mission_id);
    }
  } else {
    reconf_status_t m;
    st = rc_message_status_decode(buf, size, &m, why, why_size);
    if (st == RC_OK) {
      REENCODE(reconf_status_t, m);
      reconf_status_t_decode_cleanup(&m);
    } else {
      assert_null(m.last_error);
    }
  }
  if (st == RC_OK) {
    assert_int_equal(again, (int)size);
  }
  return st;
}

static void put32(unsigned char *p, uint32_t v) {
  for (int b = 0; b < 4; b++) {
    p[b] = (unsigned char)(v >> (24 - 8 * b));
  }
}

/* The offset of field `name` in the sample of type w (walks the sample's
 * layout: counts and strings as encoded). */
static size_t offset_of(which_t w, const unsigned char *buf, const char *name) {
  const rc_wire_type_t *t = layout_of(w);
  int64_t val[RC_WIRE_MAX_FIELDS] = {0};
  size_t at = 8;
  for (size_t i = 0; i < t->fields; i++) {
    const rc_wire_field_t *f = &t->field[i];
    if (strcmp(f->name, name) == 0) {
      return at;
    }
    static const size_t bytes[] = {1, 2, 4, 8, 8, 1, 0};
    size_t count = 1;
    for (int d = 0; d < 2 && f->dim[d] != NULL; d++) {
      count *= (size_t)val[rc_wire_field_index(t, f->dim[d])];
    }
    if (f->kind == RC_WIRE_STRING) {
      const uint32_t len = (uint32_t)buf[at] << 24 | (uint32_t)buf[at + 1] << 16 |
                           (uint32_t)buf[at + 2] << 8 | buf[at + 3];
      at += 4 + len;
      continue;
    }
    if (f->dim[0] == NULL && f->kind == RC_WIRE_INT32) {
      val[i] = (int32_t)((uint32_t)buf[at] << 24 | (uint32_t)buf[at + 1] << 16 |
                         (uint32_t)buf[at + 2] << 8 | buf[at + 3]);
    } else if (f->dim[0] == NULL && f->kind == RC_WIRE_INT16) {
      val[i] = (int16_t)((uint16_t)buf[at] << 8 | buf[at + 1]);
    }
    at += count * bytes[f->kind];
  }
  fail_msg("no field %s", name);
  return 0;
}

/* ---- tests -------------------------------------------------------------- */

static void good_messages_pass_and_decode(void **state) {
  (void)state;
  for (which_t w = 0; w < TYPES; w++) {
    int size = 0;
    unsigned char *buf = encode(w, &size);
    char why[256] = "";
    if (decode(w, buf, (size_t)size, why, sizeof why) != RC_OK) {
      fail_msg("%s: %s", layout_of(w)->name, why);
    }
    rc_wire_values_t v;
    assert_int_equal(rc_wire_check(layout_of(w), buf, (size_t)size, NULL, 0, &v, why, sizeof why),
                     RC_OK);
    free(buf);
  }
  /* every layout's own sample: lcm-gen reads exactly what the layout says */
  for (which_t w = 0; w < TYPES; w++) {
    unsigned char buf[4096];
    const size_t size = layout_encode(layout_of(w), buf, sizeof buf);
    char why[256] = "";
    if (decode(w, buf, size, why, sizeof why) != RC_OK) {
      fail_msg("%s from its layout: %s", layout_of(w)->name, why);
    }
  }
  /* the values the decoders give are the ones sent */
  int size = 0;
  unsigned char *buf = encode(MISSION, &size);
  reconf_mission_t m;
  char why[256];
  assert_int_equal(rc_message_mission_decode(buf, (size_t)size, &m, why, sizeof why), RC_OK);
  assert_string_equal(m.mission_id, "m1");
  assert_int_equal(m.speed_count, 3);
  assert_true(m.speed_mps[1] == 4.2);
  reconf_mission_t_decode_cleanup(&m);
  free(buf);
}

static void every_truncation_and_trailing_bytes_are_refused(void **state) {
  (void)state;
  for (which_t w = 0; w < TYPES; w++) {
    int size = 0;
    unsigned char *buf = encode(w, &size);
    for (int cut = 0; cut < size; cut++) {
      unsigned char *part = malloc(cut > 0 ? (size_t)cut : 1); /* exact: ASan sees overreads */
      memcpy(part, buf, (size_t)cut);
      char why[256] = "";
      assert_int_equal(decode(w, part, (size_t)cut, why, sizeof why), RC_E_INVALID_ARG);
      assert_non_null(strstr(why, layout_of(w)->name));
      free(part);
    }
    unsigned char *more = malloc((size_t)size + 3);
    memcpy(more, buf, (size_t)size);
    memset(more + size, 0, 3);
    char why[256] = "";
    assert_int_equal(decode(w, more, (size_t)size + 3, why, sizeof why), RC_E_INVALID_ARG);
    if (strstr(why, "trailing bytes: 3") == NULL) {
      fail_msg("%s", why);
    }
    free(more);
    free(buf);
  }
}

/* The packets that crash lcm-gen 1.3.1's decoders, and their kin. */
static void crash_inputs_are_refused_with_the_field_named(void **state) {
  (void)state;
  const struct {
    which_t w;
    const char *field;
    int skip; /* bytes past the field's start (into a string's bytes) */
    uint32_t value;
    const char *needle;
  } cases[] = {
      {HEALTH, "weight_count", 0, 0x10000000u, "weight_count 268435456 outside 0..1000"},
      {HEALTH, "particle_count", 0, 0x10000000u, "particle_count 268435456 outside 1..1000"},
      {HEALTH, "state_dim", 0, 0x10000000u, "state_dim 268435456 outside 0..32"},
      {HEALTH, "mission_id", 0, 0xffffffffu, "mission_id: length -1 outside 1..64"},
      {HEALTH, "mission_id", 0, 0u, "mission_id: length 0"},
      {MISSION, "speed_count", 0, 0x10000000u, "speed_count 268435456 outside 0..64"},
      {MISSION, "speed_count", 0, 0xffffffffu, "speed_count -1 outside 0..64"},
      {MISSION, "speed_count", 0, 2u, "trailing bytes"},
      {MISSION, "speed_count", 0, 5u, "truncated: speed_mps needs 5 x 8 bytes"},
      {MISSION, "speed_sd_count", 0, 2u, "speed_sd_count 2"},
      {MISSION, "speed_sd_count", 0, 0xffffffffu, "speed_sd_count -1 outside 0..64"},
      {MISSION, "sea_state_count", 0, 9u, "sea_state_count 9 outside 0..8"},
      {MISSION, "sea_state_count", 0, 0xffffffffu, "sea_state_count -1 outside 0..8"},
      {MISSION, "sea_state_count", 0, 1u, "truncated: sea_state_weight needs 1 x 8 bytes"},
      {MISSION, "mission_id", 0, 0xffffffffu, "mission_id: length -1 outside 1..64"},
      {MISSION, "mission_id", 0, 0u, "mission_id: length 0 outside 1..64"},
      {MISSION, "mission_id", 0, 0x7fffffffu, "mission_id: length 2147483647"},
      {MISSION, "mission_id", 0, 2u, "mission_id: not one NUL-terminated string"},
      {MISSION, "mission_id", 4, 0x6d317800u, "mission_id: not one NUL-terminated"},
      {DECISION, "unit_count", 0, 0xffff0000u, "unit_count -1 outside 1..16"},
      {DECISION, "unit_count", 0, 0x00000000u, "unit_count 0 outside 1..16"}, /* fuzz: NULL memcpy */
      {DECISION, "plan_steps", 0, 0x10000000u, "plan_steps 268435456 outside 0..64"},
      {DECISION, "status_text", 0, 0xffffffffu, "status_text: length -1"},
      {DECISION, "configuration_name", 0, 0x1000u, "configuration_name: length 4096 outside"},
      {STATUS, "alive", 0, 0x02000000u, "alive = 2: a boolean must be 0 or 1"},
      {STATUS, "last_error", 0, 0u, "last_error: length 0"},
      {STATUS, "last_error", 0, 0xfffffff0u, "last_error: length -16"},
  };
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    int size = 0;
    unsigned char *buf = encode(cases[c].w, &size);
    const size_t at = offset_of(cases[c].w, buf, cases[c].field) + (size_t)cases[c].skip;
    assert_true(at + 4 <= (size_t)size);
    put32(buf + at, cases[c].value);
    char why[256] = "";
    assert_int_equal(decode(cases[c].w, buf, (size_t)size, why, sizeof why), RC_E_INVALID_ARG);
    if (strstr(why, cases[c].needle) == NULL) {
      fail_msg("case %zu: '%s' does not say '%s'", c, why, cases[c].needle);
    }
    free(buf);
  }
  /* an unterminated string at the very end of a packet */
  int size = 0;
  unsigned char *buf = encode(STATUS, &size);
  buf[size - 1] = 'x';
  char why[256] = "";
  assert_int_equal(decode(STATUS, buf, (size_t)size, why, sizeof why), RC_E_INVALID_ARG);
  assert_non_null(strstr(why, "last_error: not one NUL-terminated"));
  free(buf);
  /* a health estimate's weight_count neither 0 nor particle_count */
  buf = encode(HEALTH, &size);
  put32(buf + offset_of(HEALTH, buf, "weight_count"), 3u);
  assert_int_equal(decode(HEALTH, buf, (size_t)size - 8, why, sizeof why), RC_E_INVALID_ARG);
  assert_non_null(strstr(why, "weight_count 3: must be 0 or particle_count 4"));
  free(buf);
}

static uint64_t rng_state = 0x9e3779b97f4a7c15u;
static uint32_t next_random(void) {
  rng_state ^= rng_state << 13;
  rng_state ^= rng_state >> 7;
  rng_state ^= rng_state << 17;
  return (uint32_t)(rng_state >> 16);
}

/* Hostile 2- and 4-byte values at every byte offset, and random bodies of
 * random length behind the valid type hash: each is refused or decodes to a
 * message that re-encodes to its bytes; none reads outside the packet. */
static void hostile_counts_at_every_offset_and_random_bodies(void **state) {
  (void)state;
  const uint32_t hostile[] = {0x10000000u, 0xffffffffu, 0u, 1u, 0x7fffffffu, 0x80000000u,
                              0x20000000u, 0x40000001u, 0x0000ffffu, 0xffff0000u};
  for (which_t w = 0; w < TYPES; w++) {
    int size = 0;
    unsigned char *buf = encode(w, &size);
    unsigned char *bad = malloc((size_t)size);
    int refused = 0, passed = 0;
    for (int at = 8; at < size; at++) {
      for (size_t h = 0; h < sizeof hostile / sizeof hostile[0]; h++) {
        for (int width = 2; width <= 4; width += 2) {
          memcpy(bad, buf, (size_t)size);
          for (int b = 0; b < width && at + b < size; b++) {
            bad[at + b] = (unsigned char)(hostile[h] >> (8 * (width - 1 - b)));
          }
          char why[256];
          if (decode(w, bad, (size_t)size, why, sizeof why) == RC_OK) {
            passed++;
          } else {
            refused++;
          }
        }
      }
    }
    assert_true(refused > 0 && passed > 0);
    free(bad);
    for (int trial = 0; trial < 3000; trial++) {
      const size_t len = 8 + next_random() % (size_t)(2 * size);
      unsigned char *body = malloc(len);
      memcpy(body, buf, 8);
      for (size_t i = 8; i < len; i++) {
        /* mostly small numbers, so counts are often plausible */
        body[i] = (unsigned char)(next_random() % 4 == 0 ? next_random() : next_random() % 5);
      }
      char why[256];
      (void)decode(w, body, len, why, sizeof why);
      free(body);
    }
    free(buf);
  }
}

/* A packet of one type on another type's decoder names what it expected. */
static void another_type_is_refused(void **state) {
  (void)state;
  int size = 0;
  unsigned char *buf = encode(HEALTH, &size);
  char why[256] = "";
  assert_int_equal(decode(MISSION, buf, (size_t)size, why, sizeof why), RC_E_INVALID_ARG);
  assert_non_null(strstr(why, "not a reconf.mission_t"));
  assert_int_equal(decode(HEALTH, NULL, 0, why, sizeof why), RC_E_INVALID_ARG);
  free(buf);
}

/* What a bad mission packet cannot do: change the mission accepted before. */
static void refused_mission_packet_keeps_the_known_mission(void **state) {
  (void)state;
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  rc_mission_state_t known;
  memset(&known, 0, sizeof known);
  int size = 0;
  unsigned char *buf = encode(MISSION, &size);
  reconf_mission_t m;
  char why[256];
  assert_int_equal(rc_message_mission_decode(buf, (size_t)size, &m, why, sizeof why), RC_OK);
  assert_int_equal(rc_message_mission_apply(&known, &m, &scenario.vessel, &scenario.system, why,
                                            sizeof why),
                   RC_OK);
  reconf_mission_t_decode_cleanup(&m);
  const rc_mission_state_t before = known;
  put32(buf + offset_of(MISSION, buf, "speed_count"), 0x10000000u);
  assert_int_equal(rc_message_mission_decode(buf, (size_t)size, &m, why, sizeof why),
                   RC_E_INVALID_ARG);
  assert_memory_equal(&before, &known, sizeof known);
  free(buf);
}

/* ---- made-up layouts: what the shipped ones do not use -------------------------------- */

static int64_t made_up_hash(void) { return 0x0102030405060708; }

/* n flags, n names, m (0 or n), a boolean: a boolean array and a string
 * array, which no reconf type has, and a zero_or on an int16. */
static const rc_wire_field_t made_up_fields[] = {
    {.name = "n", .kind = RC_WIRE_INT8, .bounded = 1, .min = 0, .max = 4},
    {.name = "flags", .kind = RC_WIRE_BOOLEAN, .dim = {"n", NULL}},
    {.name = "names", .kind = RC_WIRE_STRING, .dim = {"n", NULL}, .max = 8},
    {.name = "m", .kind = RC_WIRE_INT16, .bounded = 1, .min = 0, .max = 3, .zero_or = "n"},
    {.name = "ok", .kind = RC_WIRE_BOOLEAN},
};
static const rc_wire_type_t made_up = {.name = "test.made_up_t", .hash = made_up_hash,
                                       .field = made_up_fields, .fields = 5};

/* hash, n = 2, flags {1, 0}, names {"ab", "c"}, m = 2, ok = 1 */
static const unsigned char made_up_packet[] = {1, 2, 3, 4, 5, 6, 7, 8, 2, 1, 0,
                                               0, 0, 0, 3, 'a', 'b', 0, 0, 0, 0, 2, 'c', 0,
                                               0, 2, 1};
enum { AT_FLAG1 = 10, AT_NAME1_LEN = 21, AT_M = 25 }; /* m: bytes 24, 25 */

static rc_status_t check_made_up(const unsigned char *p, const rc_wire_override_t *o, size_t n,
                                 char *why) {
  return rc_wire_check(&made_up, p, sizeof made_up_packet, o, n, NULL, why, 256);
}

static void made_up_layout_checks_boolean_and_string_arrays(void **state) {
  (void)state;
  rc_wire_values_t v;
  char why[256] = "";
  assert_int_equal(rc_wire_check(&made_up, made_up_packet, sizeof made_up_packet, NULL, 0, &v,
                                 why, sizeof why),
                   RC_OK);
  assert_true(v.value[0] == 2 && v.value[3] == 2 && v.value[4] == 1);
  const struct {
    size_t at;
    unsigned char byte;
    const char *needle;
  } bad[] = {
      {AT_FLAG1, 2, "test.made_up_t: flags[1] = 2: a boolean must be 0 or 1"},
      {AT_NAME1_LEN, 9, "names[1]: length 9 outside 1..8"},
      {AT_M, 1, "m 1: must be 0 or n 2"},
      {AT_M, 0xff, "m 255 outside 0..3"},
  };
  for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
    unsigned char p[sizeof made_up_packet];
    memcpy(p, made_up_packet, sizeof p);
    p[bad[b].at] = bad[b].byte;
    assert_int_equal(check_made_up(p, NULL, 0, why), RC_E_INVALID_ARG);
    if (strstr(why, bad[b].needle) == NULL) {
      fail_msg("case %zu: '%s' does not say '%s'", b, why, bad[b].needle);
    }
  }
  /* m = 0 is the other value zero_or admits */
  unsigned char zero_m[sizeof made_up_packet];
  memcpy(zero_m, made_up_packet, sizeof zero_m);
  zero_m[AT_M] = 0;
  assert_int_equal(check_made_up(zero_m, NULL, 0, why), RC_OK);
}

/* Overrides only narrow a bound: a looser one, or one without a name, is
 * ignored. */
static void overrides_only_narrow_bounds(void **state) {
  (void)state;
  char why[256] = "";
  const rc_wire_override_t looser[] = {{NULL, 0}, {"n", 100}, {"m", 0}};
  assert_int_equal(check_made_up(made_up_packet, looser, 2, why), RC_OK);
  const rc_wire_override_t narrower[] = {{"n", 1}};
  assert_int_equal(check_made_up(made_up_packet, narrower, 1, why), RC_E_INVALID_ARG);
  assert_non_null(strstr(why, "n 2 outside 0..1"));
}

/* A layout that names a field it cannot use is refused as a bad layout, not
 * read; so are the caller's own errors. */
static void bad_layouts_and_arguments_are_refused(void **state) {
  (void)state;
  char why[256] = "";
  const rc_wire_field_t unbounded = {.name = "n", .kind = RC_WIRE_INT8};
  const struct {
    size_t field;
    rc_wire_field_t replacement;
    const char *needle;
  } bad[] = {
      {1, {.name = "flags", .kind = RC_WIRE_BOOLEAN, .dim = {"nope", NULL}},
       "flags: bad layout (dimension nope)"},
      {1, {.name = "flags", .kind = RC_WIRE_BOOLEAN, .dim = {"ok", NULL}},
       "flags: bad layout (dimension ok)"}, /* a later field */
      {0, unbounded, "flags: bad layout (dimension n)"},
      {3, {.name = "m", .kind = RC_WIRE_INT16, .bounded = 1, .max = 3, .zero_or = "nope"},
       "m: bad layout (nope)"},
  };
  for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
    rc_wire_field_t fields[5];
    memcpy(fields, made_up_fields, sizeof fields);
    fields[bad[b].field] = bad[b].replacement;
    const rc_wire_type_t t = {.name = "test.made_up_t", .hash = made_up_hash, .field = fields,
                              .fields = 5};
    assert_int_equal(rc_wire_check(&t, made_up_packet, sizeof made_up_packet, NULL, 0, NULL, why,
                                   sizeof why),
                     RC_E_INVALID_ARG);
    if (strstr(why, bad[b].needle) == NULL) {
      fail_msg("case %zu: '%s' does not say '%s'", b, why, bad[b].needle);
    }
  }
  const unsigned char *p = made_up_packet;
  const size_t size = sizeof made_up_packet;
  rc_wire_type_t too_many = made_up;
  too_many.fields = RC_WIRE_MAX_FIELDS + 1;
  assert_int_equal(rc_wire_check(NULL, p, size, NULL, 0, NULL, why, sizeof why), RC_E_INVALID_ARG);
  assert_int_equal(rc_wire_check(&too_many, p, size, NULL, 0, NULL, why, sizeof why),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_wire_check(&made_up, NULL, 1, NULL, 0, NULL, why, sizeof why),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_wire_check(&made_up, p, size, NULL, 1, NULL, why, sizeof why),
                   RC_E_INVALID_ARG);
  /* a size no message has is refused before a byte is read */
  assert_int_equal(rc_wire_check(&made_up, p, RC_WIRE_MAX_BYTES + 1, NULL, 0, NULL, why,
                                 sizeof why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(why, "larger than any message"));
  assert_int_equal(rc_wire_field_index(NULL, "n"), -1);
  assert_int_equal(rc_wire_field_index(&made_up, NULL), -1);
  assert_int_equal(rc_wire_field_index(&made_up, "nope"), -1);
  assert_int_equal(rc_wire_field_index(&made_up, "ok"), 4);
}

/* The reason is cut to the room given, and no room is no reason: the
 * verdict is the same. */
static void the_reason_fits_the_room_given(void **state) {
  (void)state;
  unsigned char p[sizeof made_up_packet];
  memcpy(p, made_up_packet, sizeof p);
  p[AT_FLAG1] = 2;
  char why[8] = "xxxxxxx";
  assert_int_equal(rc_wire_check(&made_up, p, sizeof p, NULL, 0, NULL, why, 5), RC_E_INVALID_ARG);
  assert_string_equal(why, "test");
  assert_int_equal(rc_wire_check(&made_up, p, sizeof p, NULL, 0, NULL, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_wire_check(&made_up, p, sizeof p, NULL, 0, NULL, why, 0), RC_E_INVALID_ARG);
  assert_string_equal(why, "test");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(layouts_are_the_lcm_files),
      cmocka_unit_test(good_messages_pass_and_decode),
      cmocka_unit_test(every_truncation_and_trailing_bytes_are_refused),
      cmocka_unit_test(crash_inputs_are_refused_with_the_field_named),
      cmocka_unit_test(hostile_counts_at_every_offset_and_random_bodies),
      cmocka_unit_test(another_type_is_refused),
      cmocka_unit_test(refused_mission_packet_keeps_the_known_mission),
      cmocka_unit_test(made_up_layout_checks_boolean_and_string_arrays),
      cmocka_unit_test(overrides_only_narrow_bounds),
      cmocka_unit_test(bad_layouts_and_arguments_are_refused),
      cmocka_unit_test(the_reason_fits_the_room_given),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
