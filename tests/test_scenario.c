/* Scenarios (reconf/scenario.h): the built-in reference scenario, INI
 * parsing with its error reports, and the dump that parses back exactly. */
#include "unit.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/scenario.h"

static rc_scenario_t reference(void) {
  rc_scenario_t s;
  rc_scenario_default(&s);
  return s;
}

/* Whole dump text in a malloc'd buffer. */
static char *dump(const rc_scenario_t *s) {
  const size_t len = rc_scenario_dump(s, NULL, 0);
  assert_true(len > 0);
  char *buf = malloc(len + 1);
  assert_non_null(buf);
  assert_int_equal(rc_scenario_dump(s, buf, len + 1), len);
  assert_int_equal(strlen(buf), len);
  return buf;
}

/* Field-by-field, bit-for-bit comparison, then the whole struct. */
#define SAME(field) assert_memory_equal(&a->field, &b->field, sizeof a->field)
static void assert_same_scenario(const rc_scenario_t *a, const rc_scenario_t *b) {
  SAME(vessel.mass_kg);
  SAME(vessel.thrust_deduction);
  SAME(vessel.water_resistance_coeff);
  SAME(vessel.air_resistance_coeff);
  SAME(vessel.frontal_area_m2);
  SAME(vessel.wetted_area_m2);
  SAME(vessel.water_density_kg_m3);
  SAME(vessel.air_density_kg_m3);
  SAME(vessel.loss_factor);
  SAME(vessel.propeller_diameter_m);
  SAME(vessel.wake_fraction);
  SAME(vessel.propellers);
  SAME(vessel.kt_intercept);
  SAME(vessel.kt_slope);
  SAME(vessel.kp_intercept);
  SAME(vessel.kp_slope);
  SAME(propulsion.engine.rated_power_kw);
  SAME(propulsion.engine.min_power_fraction);
  SAME(propulsion.engine.critical_leak_area_m2);
  SAME(propulsion.engine.max_leak_area_m2);
  SAME(propulsion.engine.boost_pressure_pa);
  SAME(propulsion.engine.ambient_pressure_pa);
  SAME(propulsion.engine.idle_speed_rpm);
  SAME(propulsion.engine.speed_range_rpm);
  SAME(propulsion.engine.vibration_points);
  SAME(propulsion.engine.vibration_speed_rpm);
  SAME(propulsion.engine.vibration_factor);
  SAME(propulsion.engine.operating_hours);
  SAME(propulsion.engine.rel_tol);
  SAME(propulsion.engine.abs_tol_m2);
  SAME(propulsion.motor.rated_power_kw);
  SAME(propulsion.motor.failure_eccentricity);
  SAME(propulsion.motor.growth_base);
  SAME(propulsion.electrical.efficiency);
  SAME(propulsion.electrical.hotel_load_kw);
  SAME(priors.c_p);
  SAME(priors.c_n);
  SAME(priors.alpha);
  SAME(initial_state);
  SAME(steps);
  SAME(speed_mps);
  assert_memory_equal(a, b, sizeof *a);
}

/* dump -> parse onto the reference -> identical struct and identical text. */
static void assert_round_trip(const rc_scenario_t *src) {
  char *text = dump(src);
  rc_scenario_t back = reference();
  rc_scenario_error_t err;
  rc_status_t st = rc_scenario_parse(&back, text, &err);
  if (st != RC_OK) {
    fail_msg("dump did not parse: line %d [%s] %s: %s", err.line, err.section, err.key,
             err.message);
  }
  assert_same_scenario(src, &back);
  char *again = dump(&back);
  assert_string_equal(text, again);
  /* inih's limit: 197 characters a line. */
  size_t len = 0;
  for (const char *p = text; *p; p++) {
    len = *p == '\n' ? 0 : len + 1;
    assert_true(len <= 197);
  }
  free(text);
  free(again);
}

static void default_scenario_is_the_reference_page(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  /* Mission */
  const double speeds[] = {4.4, 5.35, 4.2, 5.55, 4.5, 5.15, 4.2, 5.55,
                           4.4, 5.45, 4.3, 5.9,  4.2, 6.0,  4.2, 6.1};
  assert_int_equal(s.steps, 16);
  for (size_t t = 0; t < 16; t++) {
    assert_true(s.speed_mps[t] == speeds[t]);
  }
  /* Vessel, Table 1 */
  assert_true(s.vessel.mass_kg == 145000.0);
  assert_true(s.vessel.thrust_deduction == 0.2);
  assert_true(s.vessel.water_resistance_coeff == 0.0043);
  assert_true(s.vessel.air_resistance_coeff == 0.8);
  assert_true(s.vessel.frontal_area_m2 == 9.0);
  assert_true(s.vessel.wetted_area_m2 == 100.0);
  assert_true(s.vessel.water_density_kg_m3 == 1023.0);
  assert_true(s.vessel.air_density_kg_m3 == 1.225);
  assert_true(s.vessel.loss_factor == 1.0);
  assert_true(s.vessel.propeller_diameter_m == 1.4);
  assert_true(s.vessel.wake_fraction == 0.1);
  assert_true(s.vessel.propellers == 2.0);
  assert_true(s.vessel.kt_intercept == 0.4 && s.vessel.kt_slope == 0.364);
  assert_true(s.vessel.kp_intercept == 0.06 && s.vessel.kp_slope == 0.0545);
  /* Electrical chain */
  assert_true(s.propulsion.electrical.efficiency == 0.85);
  assert_true(s.propulsion.electrical.hotel_load_kw == 6.0);
  /* Engine */
  const rc_engine_params_t *e = &s.propulsion.engine;
  assert_true(e->rated_power_kw == 108.0);
  assert_true(e->min_power_fraction == 0.25);
  assert_true(e->critical_leak_area_m2 == 0.002);
  assert_true(e->max_leak_area_m2 == 0.01);
  assert_true(e->boost_pressure_pa == 1.0e5);
  assert_true(e->ambient_pressure_pa == 1.01325e5);
  assert_true(e->idle_speed_rpm == 1000.0);
  assert_true(e->speed_range_rpm == 800.0);
  assert_true(e->operating_hours == 3.5);
  const double x[] = {0.0, 800.0, 1000.0, 1800.0, 2000.0, 2500.0};
  const double y[] = {0.0, 0.1, 0.3, 0.1, 0.5, 1.0};
  assert_int_equal(e->vibration_points, 6);
  for (int i = 0; i < 6; i++) {
    assert_true(e->vibration_speed_rpm[i] == x[i] && e->vibration_factor[i] == y[i]);
  }
  /* Motor */
  assert_true(s.propulsion.motor.rated_power_kw == 35.0);
  assert_true(s.propulsion.motor.failure_eccentricity == 10.0);
  assert_true(s.propulsion.motor.growth_base == 0.6);
  /* Priors, Eq. 21 */
  assert_true(s.priors.c_p.mean == 1.4e-12 && s.priors.c_p.sd == 2e-13);
  assert_true(s.priors.c_n.mean == 1.2e-8 && s.priors.c_n.sd == 2e-9);
  assert_true(s.priors.alpha.mean == 0.1 && s.priors.alpha.sd == 3e-3);
  /* Initial state, Eq. 19 */
  assert_true(s.initial_state[RC_L1] == 0.0 && s.initial_state[RC_L2] == 0.0);
  assert_true(s.initial_state[RC_E1] == 2e-3 && s.initial_state[RC_E2] == 1e-5);
  assert_int_equal(rc_scenario_validate(&s, NULL), RC_OK);
}

static void default_scenario_mission_has_16_steps_from_its_speeds(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  rc_mission_t m;
  assert_int_equal(rc_scenario_mission(&s, &m), RC_OK);
  assert_int_equal(m.steps, 16);
  for (size_t t = 0; t < 16; t++) {
    rc_vessel_operating_point_t op;
    assert_int_equal(rc_vessel_operating_point(&s.vessel, s.speed_mps[t], &op), RC_OK);
    assert_true(m.demand[t].motor_power_kw == op.power_kw);
    assert_close(m.demand[t].engine_demand_kw, op.power_kw / 0.85 + 6.0, 1e-14, 0.0);
  }
}

static void dump_of_reference_parses_back_identically(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  assert_round_trip(&s);
}

/* Many values changed, several needing all 17 digits, and a 40-step mission
 * (five lines of speeds). */
static rc_scenario_t modified(size_t steps) {
  rc_scenario_t s = reference();
  s.steps = steps;
  for (size_t t = 0; t < steps; t++) {
    s.speed_mps[t] = 3.0 + 0.0731 * (double)t + 1e-13 * (double)(t * t);
  }
  s.speed_mps[3] = 1.0 / 3.0;
  s.speed_mps[5] = 0.0;
  for (size_t t = steps; t < RC_MAX_STEPS; t++) {
    s.speed_mps[t] = reference().speed_mps[t]; /* unused tail as in the reference */
  }
  s.vessel.mass_kg = 150000.5;
  s.vessel.kt_slope = 0.35;
  s.vessel.wake_fraction = 0.1 + 1e-16;
  s.propulsion.engine.rated_power_kw = 123.456;
  s.propulsion.engine.rel_tol = 1e-9;
  s.propulsion.engine.abs_tol_m2 = 3e-13;
  s.propulsion.engine.vibration_points = 9;
  for (size_t i = 0; i < 9; i++) {
    s.propulsion.engine.vibration_speed_rpm[i] = 300.0 * (double)i + 0.125;
    s.propulsion.engine.vibration_factor[i] = 1.0 / (1.0 + (double)i);
  }
  s.propulsion.motor.growth_base = 0.55;
  s.propulsion.motor.failure_eccentricity = 12.0;
  s.propulsion.electrical.efficiency = 0.9;
  s.propulsion.electrical.hotel_load_kw = 7.25;
  s.priors.c_p.mean = 1.7e-12;
  s.priors.c_p.sd = 3.3e-13;
  s.priors.alpha.mean = 0.1 / 3.0;
  s.initial_state[RC_L1] = 1e-4;
  s.initial_state[RC_L2] = 2.5e-4;
  s.initial_state[RC_E1] = 3e-3;
  s.initial_state[RC_E2] = 0.0;
  return s;
}

static void dump_of_modified_scenario_with_40_steps_parses_back_identically(void **state) {
  (void)state;
  rc_scenario_t s = modified(40);
  assert_int_equal(rc_scenario_validate(&s, NULL), RC_OK);
  assert_round_trip(&s);
  /* 40 speeds do not fit on one line: the dump continues the list. */
  char *text = dump(&s);
  const char *at = strstr(text, "speeds_mps =");
  assert_non_null(at);
  int continuation_lines = 0;
  for (const char *p = strchr(at, '\n'); p && (p[1] == ' ' || p[1] == '\t');
       p = strchr(p + 1, '\n')) {
    continuation_lines++;
  }
  assert_true(continuation_lines >= 2);
  free(text);
}

static void dump_of_longest_mission_parses_back_identically(void **state) {
  (void)state;
  rc_scenario_t s = modified(RC_MAX_STEPS);
  assert_round_trip(&s);
  /* The shortest lists: one step, a one-row vibration table. */
  rc_scenario_t one = reference();
  one.steps = 1;
  one.speed_mps[0] = 5.25;
  one.propulsion.engine.vibration_points = 1;
  one.propulsion.engine.vibration_speed_rpm[0] = 1500.0;
  one.propulsion.engine.vibration_factor[0] = 0.7;
  assert_round_trip(&one);
}

static void dump_reports_full_length_and_truncates_safely(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  char *full = dump(&s);
  const size_t len = strlen(full);
  char small[32];
  memset(small, 'x', sizeof small);
  assert_int_equal(rc_scenario_dump(&s, small, 20), len);
  assert_int_equal(strlen(small), 19);
  assert_memory_equal(small, full, 19);
  assert_true(small[20] == 'x'); /* nothing written past the size given */
  char *exact = malloc(len);
  assert_non_null(exact);
  assert_int_equal(rc_scenario_dump(&s, exact, len), len); /* one short: truncated */
  assert_int_equal(strlen(exact), len - 1);
  free(exact);
  free(full);
}

static void every_documented_key_appears_in_the_dump_under_its_section(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  char *text = dump(&s);
  const size_t n = rc_scenario_key_count();
  assert_true(n >= 40);
  assert_null(rc_scenario_key_info(n));
  for (size_t i = 0; i < n; i++) {
    const rc_scenario_key_info_t *k = rc_scenario_key_info(i);
    assert_non_null(k);
    assert_true(k->section[0] && k->key[0] && k->unit[0] && k->meaning[0]);
    for (size_t j = 0; j < i; j++) {
      const rc_scenario_key_info_t *o = rc_scenario_key_info(j);
      assert_false(strcmp(o->section, k->section) == 0 && strcmp(o->key, k->key) == 0);
    }
    char header[64], line[80];
    snprintf(header, sizeof header, "[%s]\n", k->section);
    snprintf(line, sizeof line, "\n%s = ", k->key);
    const char *sec = strstr(text, header);
    assert_non_null(sec);
    const char *next_sec = strstr(sec + 1, "\n[");
    const char *key = strstr(sec, line);
    assert_non_null(key);
    assert_true(next_sec == NULL || key < next_sec);
  }
  free(text);
}

/* --- Overrides --- */

static rc_scenario_t parse_ok(const char *text) {
  rc_scenario_t s = reference();
  rc_scenario_error_t err;
  rc_status_t st = rc_scenario_parse(&s, text, &err);
  if (st != RC_OK) {
    fail_msg("rejected (%d): line %d [%s] %s: %s", st, err.line, err.section, err.key,
             err.message);
  }
  return s;
}

static void overriding_one_key_changes_just_that_key(void **state) {
  (void)state;
  rc_scenario_t expected = reference();
  expected.propulsion.electrical.hotel_load_kw = 9.0;
  rc_scenario_t got = parse_ok("[electrical]\nhotel_load_kw = 9\n");
  assert_same_scenario(&expected, &got);

  expected = reference();
  expected.vessel.mass_kg = 145001.0;
  got = parse_ok("; a comment\n# another\n\n[vessel]\n  mass_kg=145001  ; kg\n");
  assert_same_scenario(&expected, &got);

  expected = reference();
  expected.propulsion.motor.rated_power_kw = 40.0;
  got = parse_ok("[motor]\nrated_power_kw = 40\n"); /* not the engine's key of that name */
  assert_same_scenario(&expected, &got);

  expected = reference();
  expected.initial_state[RC_E1] = 0.5;
  expected.initial_state[RC_E2] = 0.25;
  got = parse_ok("[initial]\neccentricity = 0.5, 0.25\n");
  assert_same_scenario(&expected, &got);
}

static void overriding_the_speed_list_sets_the_number_of_steps(void **state) {
  (void)state;
  rc_scenario_t expected = reference();
  expected.steps = 3;
  expected.speed_mps[0] = 4.4;
  expected.speed_mps[1] = 5.0;
  expected.speed_mps[2] = 6.1;
  rc_scenario_t got = parse_ok("[mission]\nspeeds_mps = 4.4, 5.0, 6.1\n");
  assert_same_scenario(&expected, &got);
  /* Continuation lines, with a comment and a blank line between them. */
  expected = reference();
  expected.steps = 5;
  const double v[] = {1, 2, 3, 4, 5};
  memcpy(expected.speed_mps, v, sizeof v);
  got = parse_ok("[mission]\nspeeds_mps = 1, 2,\n    3,  ; more below\n\n; still going\n"
                 "\t4, 5 ; end\n[vessel]\nmass_kg = 145000\n");
  assert_same_scenario(&expected, &got);
}

static void overriding_both_vibration_lists_changes_the_table_length(void **state) {
  (void)state;
  rc_scenario_t got =
      parse_ok("[engine]\nvibration_speed_rpm = 0, 1000, 2000\nvibration_factor = 0, 0.5, 1\n");
  assert_int_equal(got.propulsion.engine.vibration_points, 3);
  assert_true(got.propulsion.engine.vibration_speed_rpm[1] == 1000.0);
  assert_true(got.propulsion.engine.vibration_factor[2] == 1.0);
  /* A same-length override of one list keeps the other. */
  got = parse_ok("[engine]\nvibration_factor = 0, 0.2, 0.4, 0.2, 0.6, 1.1\n");
  assert_int_equal(got.propulsion.engine.vibration_points, 6);
  assert_true(got.propulsion.engine.vibration_factor[5] == 1.1);
  assert_true(got.propulsion.engine.vibration_speed_rpm[5] == 2500.0);
}

/* --- Errors --- */

typedef struct {
  const char *what;
  const char *text;
  rc_status_t status;
  int line;
  const char *section;
  const char *key;
} bad_case_t;

/* Every case starts with a valid override, so "unchanged" also means that
 * the good lines before the error were not applied. */
#define OK_PREFIX "[electrical]\nhotel_load_kw = 9\n"

static const bad_case_t bad_cases[] = {
    {"unknown section", OK_PREFIX "[nosuch]\nx = 1\n", RC_E_UNKNOWN_KEY, 4, "nosuch", "x"},
    {"key outside any section", "mass_kg = 1\n", RC_E_UNKNOWN_KEY, 1, "", "mass_kg"},
    {"unknown key", OK_PREFIX "[vessel]\nmass_kg = 145000\nno_such_key = 1\n",
     RC_E_UNKNOWN_KEY, 5, "vessel", "no_such_key"},
    {"malformed number", OK_PREFIX "[vessel]\n\nmass_kg = 14x5\n", RC_E_PARSE, 5, "vessel",
     "mass_kg"},
    {"text value", OK_PREFIX "[vessel]\nmass_kg = heavy\n", RC_E_PARSE, 4, "vessel", "mass_kg"},
    {"empty value", OK_PREFIX "[vessel]\nmass_kg =\n", RC_E_PARSE, 4, "vessel", "mass_kg"},
    {"empty list entry", OK_PREFIX "[mission]\nspeeds_mps = 1, , 2\n", RC_E_PARSE, 4, "mission",
     "speeds_mps"},
    {"NaN", OK_PREFIX "[engine]\nrated_power_kw = nan\n", RC_E_PARSE, 4, "engine",
     "rated_power_kw"},
    {"NaN in a list", OK_PREFIX "[mission]\nspeeds_mps = 4, NAN, 5\n", RC_E_PARSE, 4, "mission",
     "speeds_mps"},
    {"inf", OK_PREFIX "[engine]\nrated_power_kw = inf\n", RC_E_PARSE, 4, "engine",
     "rated_power_kw"},
    {"-infinity", OK_PREFIX "[vessel]\nkt_slope = -infinity\n", RC_E_PARSE, 4, "vessel",
     "kt_slope"},
    {"overflow to inf", OK_PREFIX "[vessel]\nmass_kg = 1e999\n", RC_E_PARSE, 4, "vessel",
     "mass_kg"},
    {"negative area", OK_PREFIX "[vessel]\nwetted_area_m2 = -1\n", RC_E_INVALID_ARG, 4, "vessel",
     "wetted_area_m2"},
    {"negative power", OK_PREFIX "[engine]\nrated_power_kw = -108\n", RC_E_INVALID_ARG, 4,
     "engine", "rated_power_kw"},
    {"negative prior mean", OK_PREFIX "[priors]\nc_p_mean = -1.4e-12\n", RC_E_INVALID_ARG, 4,
     "priors", "c_p_mean"},
    {"negative speed in a list", OK_PREFIX "[mission]\nspeeds_mps = 4.4, -5\n",
     RC_E_INVALID_ARG, 4, "mission", "speeds_mps"},
    {"negative initial eccentricity", OK_PREFIX "[initial]\neccentricity = 0, -1e-5\n",
     RC_E_INVALID_ARG, 4, "initial", "eccentricity"},
    {"zero efficiency", OK_PREFIX "[motor]\ngrowth_base = 0.5\n[electrical]\nefficiency = 0\n",
     RC_E_INVALID_ARG, 6, "electrical", "efficiency"},
    {"thrust deduction of one", OK_PREFIX "[vessel]\nthrust_deduction = 1\n", RC_E_INVALID_ARG,
     4, "vessel", "thrust_deduction"},
    {"leak area list of 3", OK_PREFIX "[initial]\neccentricity = 0, 0\nleak_area_m2 = 0, 0, 0\n",
     RC_E_INVALID_ARG, 5, "initial", "leak_area_m2"},
    {"leak area list of 1", OK_PREFIX "[initial]\nleak_area_m2 = 0\n", RC_E_INVALID_ARG, 4,
     "initial", "leak_area_m2"},
    {"list for a scalar", OK_PREFIX "[vessel]\nmass_kg = 1, 2\n", RC_E_INVALID_ARG, 4, "vessel",
     "mass_kg"},
    {"vibration_factor longer than speeds",
     OK_PREFIX "[engine]\nrated_power_kw = 100\nvibration_factor = 0, 0.1, 0.3, 0.1, 0.5, 1, 2\n",
     RC_E_INVALID_ARG, 5, "engine", "vibration_factor"},
    {"vibration_factor shorter than speeds", OK_PREFIX "[engine]\nvibration_factor = 0, 0.5, 1\n",
     RC_E_INVALID_ARG, 4, "engine", "vibration_factor"},
    {"vibration speeds not increasing",
     OK_PREFIX "[engine]\nvibration_speed_rpm = 0, 800, 700, 1800, 2000, 2500\n",
     RC_E_INVALID_ARG, -1, "engine", "vibration_speed_rpm"},
    {"key given twice", OK_PREFIX "[vessel]\nmass_kg = 145000\nkt_slope = 0.364\nmass_kg = 1\n",
     RC_E_PARSE, 6, "vessel", "mass_kg"},
    {"key given twice in a repeated section",
     OK_PREFIX "[vessel]\nmass_kg = 1\n[motor]\ngrowth_base = 0.6\n[vessel]\nmass_kg = 2\n",
     RC_E_PARSE, 8, "vessel", "mass_kg"},
    {"syntax error line", OK_PREFIX "[vessel]\nmass_kg = 1\nthis line has no equals sign\n",
     RC_E_PARSE, 5, "", ""},
    {"unclosed section header", OK_PREFIX "[vessel\nmass_kg = 1\n", RC_E_PARSE, 3, "", ""},
    {"syntax error before an unknown key", OK_PREFIX "[vessel]\nfoo bar\n[engine]\nbogus = 1\n",
     RC_E_PARSE, 4, "", ""},
    {"list ending with a comma", OK_PREFIX "[mission]\nspeeds_mps = 4, 5,\n", RC_E_PARSE, -1,
     "mission", "speeds_mps"},
    {"line too long", NULL, RC_E_PARSE, 4, "", ""},   /* built below */
    {"65 mission steps", NULL, RC_E_INVALID_ARG, 16, "mission", "speeds_mps"}, /* built below */
};
#define BAD_COUNT (sizeof bad_cases / sizeof bad_cases[0])

/* Parses `text` onto a non-reference scenario; returns the number of
 * mismatches, each printed. */
static int check_bad(const bad_case_t *c, const char *text) {
  rc_scenario_t s = reference();
  s.vessel.mass_kg = 150000.0; /* not the reference: any reset would show */
  const rc_scenario_t before = s;
  rc_scenario_error_t err;
  memset(&err, 0x5a, sizeof err);
  const rc_status_t st = rc_scenario_parse(&s, text, &err);
  int failures = 0;
  if (st != c->status) {
    print_error("%s: status %d (%s), expected %d; line %d [%s] %s: %s\n", c->what, st,
                rc_strerror(st), c->status, err.line, err.section, err.key, err.message);
    failures++;
  }
  if ((c->line >= 0 && err.line != c->line) || (c->line < 0 && err.line < 0) ||
      strcmp(err.section, c->section) != 0 || strcmp(err.key, c->key) != 0) {
    print_error("%s: reported line %d [%s] %s, expected line %d [%s] %s (%s)\n", c->what,
                err.line, err.section, err.key, c->line, c->section, c->key, err.message);
    failures++;
  }
  if (!(strlen(err.message) > 0 && strlen(err.message) < sizeof err.message)) {
    print_error("%s: no message\n", c->what);
    failures++;
  }
  if (memcmp(&s, &before, sizeof s) != 0) {
    print_error("%s: the scenario was changed\n", c->what);
    failures++;
  }
  /* Without an error report the outcome is the same. */
  if (rc_scenario_parse(&s, text, NULL) != c->status || memcmp(&s, &before, sizeof s) != 0) {
    print_error("%s: different outcome without an error report\n", c->what);
    failures++;
  }
  return failures;
}

static void every_bad_input_gets_its_status_line_and_key_and_changes_nothing(void **state) {
  (void)state;
  char long_text[512];
  char steps_text[1024];
  /* 41 values on one line: 4 + 40 * 5 + 13 characters > 197. */
  int n = snprintf(long_text, sizeof long_text, OK_PREFIX "[mission]\nspeeds_mps = 4.4");
  for (int i = 0; i < 40; i++) {
    n += snprintf(long_text + n, sizeof long_text - (size_t)n, ", 4.4");
  }
  snprintf(long_text + n, sizeof long_text - (size_t)n, "\n");
  /* 65 speeds over continuation lines of 5. */
  n = snprintf(steps_text, sizeof steps_text, OK_PREFIX "[mission]\nspeeds_mps = 5");
  for (int i = 1; i < 65; i++) {
    n += snprintf(steps_text + n, sizeof steps_text - (size_t)n, "%s5", i % 5 ? ", " : ",\n  ");
  }
  snprintf(steps_text + n, sizeof steps_text - (size_t)n, "\n");
  int failures = 0;
  for (size_t i = 0; i < BAD_COUNT; i++) {
    const bad_case_t *c = &bad_cases[i];
    if (c->text == NULL) {
      failures += check_bad(c, strcmp(c->what, "line too long") == 0 ? long_text : steps_text);
    } else {
      failures += check_bad(c, c->text);
    }
  }
  assert_int_equal(failures, 0);
}

static void parse_rejects_null_arguments(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  const rc_scenario_t before = s;
  assert_int_equal(rc_scenario_parse(NULL, "[vessel]\nmass_kg = 1\n", NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_scenario_parse(&s, NULL, NULL), RC_E_INVALID_ARG);
  assert_memory_equal(&s, &before, sizeof s);
  assert_int_equal(rc_scenario_validate(NULL, NULL), RC_E_INVALID_ARG);
}

static void empty_text_changes_nothing(void **state) {
  (void)state;
  rc_scenario_t expected = reference();
  rc_scenario_t got = parse_ok("");
  assert_same_scenario(&expected, &got);
  got = parse_ok("; only a comment\n\n");
  assert_same_scenario(&expected, &got);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(default_scenario_is_the_reference_page),
      cmocka_unit_test(default_scenario_mission_has_16_steps_from_its_speeds),
      cmocka_unit_test(dump_of_reference_parses_back_identically),
      cmocka_unit_test(dump_of_modified_scenario_with_40_steps_parses_back_identically),
      cmocka_unit_test(dump_of_longest_mission_parses_back_identically),
      cmocka_unit_test(dump_reports_full_length_and_truncates_safely),
      cmocka_unit_test(every_documented_key_appears_in_the_dump_under_its_section),
      cmocka_unit_test(overriding_one_key_changes_just_that_key),
      cmocka_unit_test(overriding_the_speed_list_sets_the_number_of_steps),
      cmocka_unit_test(overriding_both_vibration_lists_changes_the_table_length),
      cmocka_unit_test(every_bad_input_gets_its_status_line_and_key_and_changes_nothing),
      cmocka_unit_test(parse_rejects_null_arguments),
      cmocka_unit_test(empty_text_changes_nothing),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
