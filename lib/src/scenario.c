#include "reconf/scenario.h"

#include <assert.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* What a key's values must satisfy. */
typedef enum {
  RANGE_NONNEG,     /* x >= 0 */
  RANGE_POSITIVE,   /* x > 0 */
  RANGE_FRACTION,   /* 0 <= x < 1 */
  RANGE_UNIT,       /* 0 <= x <= 1 */
  RANGE_EFFICIENCY, /* 0 < x <= 1 */
} range_t;

/* One key: where its values live in rc_scenario_t and what they must be.
 * A scalar has max_len 1 and no count; a fixed-length list has min_len ==
 * max_len and no count; a variable list stores its length at count_offset. */
typedef struct {
  rc_scenario_key_info_t info;
  size_t offset;
  size_t min_len;
  size_t max_len;
  size_t count_offset;
  range_t range;
} key_def_t;

#define NO_COUNT SIZE_MAX
#define OFF(member) offsetof(rc_scenario_t, member)
#define SCALAR(sec, name, unit, member, range, meaning)                                       \
  {{sec, name, unit, meaning}, OFF(member), 1, 1, NO_COUNT, range}
#define LIST(sec, name, unit, member, lo, hi, count, range, meaning)                           \
  {{sec, name, unit, meaning}, OFF(member), lo, hi, count, range}

static const key_def_t keys[] = {
    LIST("mission", "speeds_mps", "m/s", speed_mps, 1, RC_MAX_STEPS, OFF(steps), RANGE_NONNEG,
         "required speed of each step; the list's length is the number of steps"),
    SCALAR("vessel", "mass_kg", "kg", vessel.mass_kg, RANGE_POSITIVE,
           "ship mass M (Eq. 10; no effect in steady state)"),
    SCALAR("vessel", "thrust_deduction", "1", vessel.thrust_deduction, RANGE_FRACTION,
           "thrust deduction coefficient t_d"),
    SCALAR("vessel", "water_resistance_coeff", "1", vessel.water_resistance_coeff,
           RANGE_NONNEG, "C_F + C_R"),
    SCALAR("vessel", "air_resistance_coeff", "1", vessel.air_resistance_coeff, RANGE_NONNEG,
           "C_air"),
    SCALAR("vessel", "frontal_area_m2", "m^2", vessel.frontal_area_m2, RANGE_NONNEG,
           "advance facing area in the air A_T"),
    SCALAR("vessel", "wetted_area_m2", "m^2", vessel.wetted_area_m2, RANGE_NONNEG,
           "wetted area S"),
    SCALAR("vessel", "water_density_kg_m3", "kg/m^3", vessel.water_density_kg_m3,
           RANGE_POSITIVE, "sea water density rho_w"),
    SCALAR("vessel", "air_density_kg_m3", "kg/m^3", vessel.air_density_kg_m3, RANGE_NONNEG,
           "air density rho_air"),
    SCALAR("vessel", "loss_factor", "1", vessel.loss_factor, RANGE_POSITIVE,
           "propeller loss factor beta"),
    SCALAR("vessel", "propeller_diameter_m", "m", vessel.propeller_diameter_m, RANGE_POSITIVE,
           "propeller diameter D"),
    SCALAR("vessel", "wake_fraction", "1", vessel.wake_fraction, RANGE_FRACTION,
           "wakefield w"),
    SCALAR("vessel", "propellers", "1", vessel.propellers, RANGE_POSITIVE,
           "propellers sharing the thrust equally"),
    SCALAR("vessel", "kt_intercept", "1", vessel.kt_intercept, RANGE_POSITIVE,
           "K_T = kt_intercept - kt_slope J"),
    SCALAR("vessel", "kt_slope", "1", vessel.kt_slope, RANGE_NONNEG, "see kt_intercept"),
    SCALAR("vessel", "kp_intercept", "1", vessel.kp_intercept, RANGE_POSITIVE,
           "K_P = kp_intercept - kp_slope J"),
    SCALAR("vessel", "kp_slope", "1", vessel.kp_slope, RANGE_NONNEG, "see kp_intercept"),
    SCALAR("electrical", "efficiency", "1", propulsion.electrical.efficiency,
           RANGE_EFFICIENCY, "generator-to-motor efficiency eta"),
    SCALAR("electrical", "hotel_load_kw", "kW", propulsion.electrical.hotel_load_kw,
           RANGE_NONNEG, "ship's own load, always on the engines"),
    SCALAR("engine", "rated_power_kw", "kW", propulsion.engine.rated_power_kw, RANGE_POSITIVE,
           "P_rated of each engine"),
    SCALAR("engine", "min_power_fraction", "1", propulsion.engine.min_power_fraction,
           RANGE_UNIT, "f: share of P_rated left with no boost"),
    SCALAR("engine", "critical_leak_area_m2", "m^2", propulsion.engine.critical_leak_area_m2,
           RANGE_POSITIVE, "A_c in g(A) = 1 / (1 + A / A_c)"),
    SCALAR("engine", "max_leak_area_m2", "m^2", propulsion.engine.max_leak_area_m2,
           RANGE_POSITIVE, "A_L,max: the leak stops growing there"),
    SCALAR("engine", "boost_pressure_pa", "Pa", propulsion.engine.boost_pressure_pa,
           RANGE_NONNEG, "dp_rated: boost at full load with no leak"),
    SCALAR("engine", "ambient_pressure_pa", "Pa", propulsion.engine.ambient_pressure_pa,
           RANGE_POSITIVE, "p_amb"),
    SCALAR("engine", "idle_speed_rpm", "rpm", propulsion.engine.idle_speed_rpm, RANGE_NONNEG,
           "engine speed at zero load"),
    SCALAR("engine", "speed_range_rpm", "rpm", propulsion.engine.speed_range_rpm, RANGE_NONNEG,
           "speed added from zero to full load: N = idle + range u"),
    LIST("engine", "vibration_speed_rpm", "rpm", propulsion.engine.vibration_speed_rpm, 1,
         RC_MAX_VIBRATION_POINTS, OFF(propulsion.engine.vibration_points), RANGE_NONNEG,
         "Table 3 speeds, strictly increasing"),
    LIST("engine", "vibration_factor", "1", propulsion.engine.vibration_factor, 1,
         RC_MAX_VIBRATION_POINTS, OFF(propulsion.engine.vibration_points), RANGE_NONNEG,
         "Table 3 scaling factors f_N, one per speed"),
    SCALAR("engine", "operating_hours", "h", propulsion.engine.operating_hours, RANGE_NONNEG,
           "engine operation integrated per step"),
    SCALAR("engine", "rel_tol", "1", propulsion.engine.rel_tol, RANGE_POSITIVE,
           "CVODE relative tolerance"),
    SCALAR("engine", "abs_tol_m2", "m^2", propulsion.engine.abs_tol_m2, RANGE_POSITIVE,
           "CVODE absolute tolerance on leak area"),
    SCALAR("motor", "rated_power_kw", "kW", propulsion.motor.rated_power_kw, RANGE_NONNEG,
           "rating of each motor"),
    SCALAR("motor", "failure_eccentricity", "1", propulsion.motor.failure_eccentricity,
           RANGE_POSITIVE, "eccentricity at which a motor fails"),
    SCALAR("motor", "growth_base", "1", propulsion.motor.growth_base, RANGE_NONNEG,
           "the 0.6 of Eq. 17"),
    SCALAR("priors", "c_p_mean", "m^2/(Pa s)", priors.c_p.mean, RANGE_NONNEG,
           "mean of C_P (Eq. 21)"),
    SCALAR("priors", "c_p_sd", "m^2/(Pa s)", priors.c_p.sd, RANGE_NONNEG,
           "standard deviation of C_P"),
    SCALAR("priors", "c_n_mean", "m^2/s", priors.c_n.mean, RANGE_NONNEG, "mean of C_N"),
    SCALAR("priors", "c_n_sd", "m^2/s", priors.c_n.sd, RANGE_NONNEG,
           "standard deviation of C_N"),
    SCALAR("priors", "alpha_mean", "1/kW", priors.alpha.mean, RANGE_NONNEG, "mean of alpha"),
    SCALAR("priors", "alpha_sd", "1/kW", priors.alpha.sd, RANGE_NONNEG,
           "standard deviation of alpha"),
    LIST("initial", "leak_area_m2", "m^2", initial_state[RC_L1], 2, 2, NO_COUNT, RANGE_NONNEG,
         "initial leak areas l1, l2 (Eq. 19)"),
    LIST("initial", "eccentricity", "1", initial_state[RC_E1], 2, 2, NO_COUNT, RANGE_NONNEG,
         "initial eccentricities e1, e2 (Eq. 19)"),
};

#define KEY_COUNT (sizeof keys / sizeof keys[0])

size_t rc_scenario_key_count(void) { return KEY_COUNT; }

const rc_scenario_key_info_t *rc_scenario_key_info(size_t i) {
  return i < KEY_COUNT ? &keys[i].info : NULL;
}

void rc_scenario_default(rc_scenario_t *s) {
  assert(s != NULL);
  static const double speeds[] = {4.4, 5.35, 4.2, 5.55, 4.5, 5.15, 4.2, 5.55,
                                  4.4, 5.45, 4.3, 5.9,  4.2, 6.0,  4.2, 6.1};
  memset(s, 0, sizeof *s);
  rc_vessel_params_default(&s->vessel);
  rc_propulsion_params_default(&s->propulsion);
  s->priors = (rc_priors_t){.c_p = {1.4e-12, 2e-13}, .c_n = {1.2e-8, 2e-9}, .alpha = {0.1, 3e-3}};
  s->initial_state[RC_L1] = 0.0;
  s->initial_state[RC_L2] = 0.0;
  s->initial_state[RC_E1] = 2e-3;
  s->initial_state[RC_E2] = 1e-5;
  s->steps = sizeof speeds / sizeof speeds[0];
  memcpy(s->speed_mps, speeds, sizeof speeds);
}

static double *values_of(rc_scenario_t *s, const key_def_t *k) {
  return (double *)(void *)((char *)s + k->offset);
}

static size_t *count_of(rc_scenario_t *s, const key_def_t *k) {
  return k->count_offset == NO_COUNT ? NULL : (size_t *)(void *)((char *)s + k->count_offset);
}

static size_t length_of(const rc_scenario_t *s, const key_def_t *k) {
  const size_t *count = count_of((rc_scenario_t *)(uintptr_t)s, k);
  return count ? *count : k->max_len;
}

static void set_error(rc_scenario_error_t *err, int line, const char *section, const char *key,
                      const char *fmt, ...) {
  if (err == NULL) {
    return;
  }
  err->line = line;
  snprintf(err->section, sizeof err->section, "%s", section ? section : "");
  snprintf(err->key, sizeof err->key, "%s", key ? key : "");
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err->message, sizeof err->message, fmt, ap);
  va_end(ap);
}

/* --- Parsing --- */

/* A line reader over a string that counts lines, so the handler knows
 * where it is (Debian's inih does not pass line numbers to handlers). */
typedef struct {
  const char *next;
  int line;
} string_stream_t;

static char *read_line(char *str, int num, void *stream) {
  string_stream_t *s = stream;
  if (*s->next == '\0' || num < 2) {
    return NULL;
  }
  int i = 0;
  while (i < num - 1 && *s->next != '\0') {
    char c = *s->next++;
    str[i++] = c;
    if (c == '\n') {
      break;
    }
  }
  str[i] = '\0';
  s->line++;
  return str;
}

typedef struct {
  string_stream_t stream;
  rc_scenario_t work;          /* edits go here; copied out only on success */
  rc_scenario_error_t error;   /* the first error */
  int failed;
  rc_status_t status;          /* the first error's code */
  size_t given_len[KEY_COUNT]; /* values parsed per key; 0 = key not given */
  int given_line[KEY_COUNT];   /* line where the key was given, for later length checks */
  size_t continuing;           /* key whose last line ended with ',', or KEY_COUNT */
} parse_ctx_t;

static const char *range_text(range_t range) {
  switch (range) {
  case RANGE_NONNEG:
    return "must be >= 0";
  case RANGE_POSITIVE:
    return "must be > 0";
  case RANGE_FRACTION:
    return "must be in [0, 1)";
  case RANGE_UNIT:
    return "must be in [0, 1]";
  case RANGE_EFFICIENCY:
    return "must be in (0, 1]";
  }
  return "out of range";
}

static int in_range(double x, range_t range) {
  switch (range) {
  case RANGE_NONNEG:
    return x >= 0.0;
  case RANGE_POSITIVE:
    return x > 0.0;
  case RANGE_FRACTION:
    return x >= 0.0 && x < 1.0;
  case RANGE_UNIT:
    return x >= 0.0 && x <= 1.0;
  case RANGE_EFFICIENCY:
    return x > 0.0 && x <= 1.0;
  }
  return 0;
}

static const key_def_t *find_key(const char *section, const char *name, int *section_known) {
  *section_known = 0;
  for (size_t i = 0; i < KEY_COUNT; i++) {
    if (strcmp(keys[i].info.section, section) == 0) {
      *section_known = 1;
      if (strcmp(keys[i].info.key, name) == 0) {
        return &keys[i];
      }
    }
  }
  return NULL;
}

/* Parse one number token [start, end): finite, fully consumed. */
static int parse_number(const char *start, const char *end, double *out, const char **why) {
  char token[64];
  while (start < end && (*start == ' ' || *start == '\t')) {
    start++;
  }
  while (end > start && (end[-1] == ' ' || end[-1] == '\t')) {
    end--;
  }
  size_t len = (size_t)(end - start);
  if (len == 0) {
    *why = "empty value";
    return 0;
  }
  if (len >= sizeof token) {
    *why = "number too long";
    return 0;
  }
  memcpy(token, start, len);
  token[len] = '\0';
  char *stop = NULL;
  double x = strtod(token, &stop);
  if (stop == token || *stop != '\0') {
    *why = "not a number";
    return 0;
  }
  if (isnan(x) || (isinf(x) && strpbrk(token, "iI") != NULL)) {
    *why = "NaN and infinity are not allowed";
    return 0;
  }
  if (!isfinite(x)) {
    *why = "number too large";
    return 0;
  }
  *out = x;
  return 1;
}

/* Parse a comma-separated list, appending to the key's values. */
static int parse_values(parse_ctx_t *ctx, const key_def_t *k, size_t index, const char *raw) {
  double *dst = values_of(&ctx->work, k);
  /* inih strips an inline " ; comment" only on a key's own line, not on the
   * indented lines that continue it, so cut it here as inih would. */
  char value[256];
  snprintf(value, sizeof value, "%s", raw);
  for (char *c = value + 1; *c; c++) {
    if (*c == ';' && (c[-1] == ' ' || c[-1] == '\t')) {
      *c = '\0';
      break;
    }
  }
  for (size_t end = strlen(value); end > 0 && (value[end - 1] == ' ' || value[end - 1] == '\t');) {
    value[--end] = '\0';
  }
  const char *p = value;
  size_t n = ctx->given_len[index];
  const char *why = NULL;
  if (n == 0) {
    ctx->given_line[index] = ctx->stream.line;
  }
  ctx->continuing = KEY_COUNT;
  for (;;) {
    const char *comma = strchr(p, ',');
    int last = (comma == NULL);
    if (comma && k->max_len > 1 && comma[1 + strspn(comma + 1, " \t")] == '\0') {
      ctx->continuing = index; /* a trailing comma: the list goes on next line */
      last = 1;
    }
    const char *end = comma ? comma : p + strlen(p);
    double x;
    if (n >= k->max_len) {
      set_error(&ctx->error, ctx->stream.line, k->info.section, k->info.key,
                "more than %zu value%s", k->max_len, k->max_len == 1 ? "" : "s");
      ctx->status = RC_E_INVALID_ARG; /* a wrong length, as when too few are given */
      return 0;
    }
    if (!parse_number(p, end, &x, &why)) {
      set_error(&ctx->error, ctx->stream.line, k->info.section, k->info.key, "%s in \"%s\"", why,
                value);
      return 0;
    }
    if (!in_range(x, k->range)) {
      set_error(&ctx->error, ctx->stream.line, k->info.section, k->info.key,
                "value %g %s (unit %s)", x, range_text(k->range), k->info.unit);
      ctx->status = RC_E_INVALID_ARG;
      return 0;
    }
    dst[n++] = x;
    if (last) {
      break;
    }
    p = comma + 1;
  }
  ctx->given_len[index] = n;
  return 1;
}

static int ini_handler_fn(void *user, const char *section, const char *name, const char *value) {
  parse_ctx_t *ctx = user;
  if (ctx->failed) {
    return 1; /* keep the first error only; inih reports its line */
  }
  int section_known = 0;
  const key_def_t *k = find_key(section, name, &section_known);
  int ok = 0;
  if (k == NULL) {
    set_error(&ctx->error, ctx->stream.line, section, name,
              section_known ? "unknown key" : "unknown section (or key outside a section)");
    ctx->status = RC_E_UNKNOWN_KEY;
  } else {
    size_t index = (size_t)(k - keys);
    if (ctx->continuing != KEY_COUNT && ctx->continuing != index) {
      set_error(&ctx->error, ctx->stream.line, section, name,
                "the list before this line ends with ',' but does not continue");
    } else if (ctx->given_len[index] > 0 && ctx->continuing != index) {
      set_error(&ctx->error, ctx->stream.line, section, name, "key given twice");
    } else {
      ok = parse_values(ctx, k, index, value);
    }
  }
  if (!ok) {
    ctx->failed = 1;
  }
  return ok;
}

/* inih (as built by Debian) cuts lines at ini_max_line; a cut line would be
 * misread, so reject long lines first with a clear message. */
static int check_line_lengths(const char *text, rc_scenario_error_t *err) {
  const size_t max_len = (size_t)ini_max_line - 3; /* '\r', '\n' and '\0' */
  int line = 1;
  size_t len = 0;
  for (const char *p = text; *p; p++) {
    if (*p == '\n') {
      line++, len = 0;
    } else if (++len > max_len) {
      set_error(err, line, "", "",
                "line longer than %zu characters; continue a list on an indented next line "
                "after a trailing ','",
                max_len);
      return 0;
    }
  }
  return 1;
}

/* Lists that share a length (the two Table 3 lists) must agree. */
static int check_list_lengths(parse_ctx_t *ctx, const rc_scenario_t *before) {
  for (size_t i = 0; i < KEY_COUNT; i++) {
    const key_def_t *k = &keys[i];
    size_t n = ctx->given_len[i];
    if (n == 0) {
      continue;
    }
    if (n < k->min_len) {
      set_error(&ctx->error, ctx->given_line[i], k->info.section, k->info.key,
                "%zu value%s given, %s%zu needed",
                n, n == 1 ? "" : "s", k->min_len == k->max_len ? "" : "at least ", k->min_len);
      return 0;
    }
    if (k->count_offset == NO_COUNT) {
      continue;
    }
    for (size_t j = 0; j < KEY_COUNT; j++) {
      if (j == i || keys[j].count_offset != k->count_offset) {
        continue;
      }
      size_t other = ctx->given_len[j] ? ctx->given_len[j] : length_of(before, &keys[j]);
      if (other != n) {
        set_error(&ctx->error, ctx->given_line[i], k->info.section, k->info.key,
                  "%zu values, but %s.%s has %zu; they must have the same length", n,
                  keys[j].info.section, keys[j].info.key, other);
        return 0;
      }
    }
    *count_of(&ctx->work, k) = n;
  }
  return 1;
}

rc_status_t rc_scenario_parse(rc_scenario_t *scenario, const char *text,
                              rc_scenario_error_t *err) {
  if (scenario == NULL || text == NULL) {
    return RC_E_INVALID_ARG;
  }
  if (err) {
    memset(err, 0, sizeof *err);
  }
  if (!check_line_lengths(text, err)) {
    return RC_E_PARSE;
  }
  parse_ctx_t ctx;
  memset(&ctx, 0, sizeof ctx);
  ctx.stream.next = text;
  ctx.work = *scenario;
  ctx.continuing = KEY_COUNT;
  ctx.status = RC_E_PARSE;
  int line = ini_parse_stream(read_line, &ctx.stream, ini_handler_fn, &ctx);
  if (line != 0) {
    /* inih returns the first error's line: ours, or a syntax error before it */
    const int ours = ctx.failed && line == ctx.error.line;
    if (!ours) {
      set_error(&ctx.error, line, "", "",
                "syntax error: expected '[section]', 'key = value' or a comment");
    }
    if (err) {
      *err = ctx.error;
    }
    return ours ? ctx.status : RC_E_PARSE;
  }
  if (ctx.continuing != KEY_COUNT) {
    const key_def_t *k = &keys[ctx.continuing];
    set_error(err, 0, k->info.section, k->info.key, "the list ends with ','");
    return RC_E_PARSE;
  }
  if (!check_list_lengths(&ctx, scenario)) {
    if (err) {
      *err = ctx.error;
    }
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = rc_scenario_validate(&ctx.work, err);
  if (st == RC_OK) {
    *scenario = ctx.work;
  }
  return st;
}

/* --- Whole-scenario checks --- */

rc_status_t rc_scenario_validate(const rc_scenario_t *s, rc_scenario_error_t *err) {
  if (s == NULL) {
    return RC_E_INVALID_ARG;
  }
  const rc_engine_params_t *e = &s->propulsion.engine;
  for (size_t i = 1; i < e->vibration_points; i++) {
    if (!(e->vibration_speed_rpm[i] > e->vibration_speed_rpm[i - 1])) {
      set_error(err, 0, "engine", "vibration_speed_rpm", "speeds must be strictly increasing");
      return RC_E_INVALID_ARG;
    }
  }
  if (e->vibration_points == 0 || s->steps == 0 || s->steps > RC_MAX_STEPS) {
    set_error(err, 0, "", "", "empty vibration table or mission");
    return RC_E_INVALID_ARG;
  }
  rc_mission_t mission;
  if (rc_scenario_mission(s, &mission) != RC_OK) {
    set_error(err, 0, "vessel", "", "the vessel model has no positive propeller speed for "
                                    "the mission's speeds");
    return RC_E_INVALID_ARG;
  }
  return RC_OK;
}

rc_status_t rc_scenario_mission(const rc_scenario_t *s, rc_mission_t *mission) {
  if (s == NULL || mission == NULL) {
    return RC_E_INVALID_ARG;
  }
  return rc_mission_build(mission, &s->vessel, &s->propulsion, s->speed_mps, s->steps);
}

/* --- Dump --- */

/* Bounded appends that keep counting past the end, like snprintf. */
typedef struct {
  char *buf;
  size_t size;
  size_t len;
} writer_t;

static void put(writer_t *w, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  char *at = w->len < w->size ? w->buf + w->len : NULL;
  size_t room = w->len < w->size ? w->size - w->len : 0;
  int n = vsnprintf(at, room, fmt, ap);
  va_end(ap);
  if (n > 0) {
    w->len += (size_t)n;
  }
}

/* The shortest %g text that reads back to exactly x. */
static void put_number(writer_t *w, double x) {
  char text[40];
  for (int precision = 1; precision <= 17; precision++) {
    snprintf(text, sizeof text, "%.*g", precision, x);
    if (strtod(text, NULL) == x) {
      break;
    }
  }
  put(w, "%s", text);
}

size_t rc_scenario_dump(const rc_scenario_t *s, char *buf, size_t size) {
  assert(s != NULL);
  writer_t w = {.buf = buf, .size = size, .len = 0};
  if (buf && size) {
    buf[0] = '\0';
  }
  put(&w, "# reconf scenario: every key with its effective value (docs/scenario.md)\n");
  const char *section = "";
  for (size_t i = 0; i < KEY_COUNT; i++) {
    const key_def_t *k = &keys[i];
    if (strcmp(section, k->info.section) != 0) {
      section = k->info.section;
      put(&w, "%s[%s]\n", i ? "\n" : "", section);
    }
    put(&w, "; %s [%s]\n%s = ", k->info.meaning, k->info.unit, k->info.key);
    const double *v = values_of((rc_scenario_t *)(uintptr_t)s, k);
    const size_t n = length_of(s, k);
    for (size_t j = 0; j < n; j++) {
      put_number(&w, v[j]);
      /* Eight values per line keeps every line within inih's limit. */
      put(&w, "%s", j + 1 == n ? "" : ((j + 1) % 8 == 0 ? ",\n    " : ", "));
    }
    put(&w, "\n");
  }
  return w.len;
}
