/* Scenarios (reconf/scenario.h): the built-in reference scenario, the
 * system description (groups, units, per-unit overrides, configurations,
 * maintenance), the error reports, the dump that parses back exactly, and
 * the example files in scenarios/. */
#define _POSIX_C_SOURCE 200809L /* opendir */

#include "unit.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/scenario.h"
#include "system_fixture.h"

#ifndef RECONF_SOURCE_DIR
#error "tests/CMakeLists.txt passes RECONF_SOURCE_DIR for the scenarios/ folder"
#endif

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
static void assert_same_unit(const rc_unit_t *a, const rc_unit_t *b) {
  assert_string_equal(a->name, b->name);
  SAME(group);
  SAME(state_dim);
  SAME(param_dim);
  SAME(model);
  SAME(min_on_steps);
  SAME(min_off_steps);
  assert_memory_equal(a, b, sizeof *a);
}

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
  SAME(steps);
  SAME(speed_mps);
  const rc_system_t *sa = &a->system, *sb = &b->system;
  assert_int_equal(sa->groups, sb->groups);
  for (size_t g = 0; g < RC_MAX_GROUPS; g++) {
    assert_string_equal(sa->group[g].name, sb->group[g].name);
    SAME(system.group[g].kind);
    SAME(system.group[g].first_unit);
    SAME(system.group[g].units);
  }
  assert_int_equal(sa->units, sb->units);
  for (size_t u = 0; u < RC_MAX_UNITS; u++) {
    assert_same_unit(&sa->unit[u], &sb->unit[u]);
  }
  SAME(system.stage[1].efficiency);
  SAME(system.stage[1].load);
  SAME(system.state_dim);
  SAME(system.param_dim);
  assert_int_equal(sa->configurations, sb->configurations);
  SAME(system.configuration);
  SAME(system.maintenance);
  assert_memory_equal(a, b, sizeof *a);
}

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

static const char *config_name(const rc_system_t *sys, size_t c) {
  static char buf[RC_CONFIGURATION_NAME_MAX];
  return rc_system_configuration_name(sys, c, buf, sizeof buf);
}

/* --- The reference --- */

static void default_scenario_is_the_reference_vessel(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  const double speeds[] = {4.4, 5.35, 4.2, 5.55, 4.5, 5.15, 4.2, 5.55,
                           4.4, 5.45, 4.3, 5.9,  4.2, 6.0,  4.2, 6.1};
  assert_int_equal(s.steps, 16);
  for (size_t t = 0; t < 16; t++) {
    assert_true(s.speed_mps[t] == speeds[t]);
  }
  assert_true(s.vessel.mass_kg == 145000.0);
  assert_true(s.vessel.thrust_deduction == 0.2);
  assert_true(s.vessel.propeller_diameter_m == 1.4);
  const rc_system_t *sys = &s.system;
  assert_true(sys->stage[1].efficiency == 0.85 && sys->stage[1].load == 6.0);
  assert_int_equal(sys->groups, 2);
  assert_string_equal(sys->group[0].name, "engine");
  assert_int_equal(sys->group[0].kind, &rc_kind_boost_leak);
  assert_string_equal(sys->group[1].name, "motor");
  assert_int_equal(sys->group[1].kind, &rc_kind_eccentricity);
  assert_int_equal(sys->units, 4);
  const char *names[] = {"E1", "E2", "M1", "M2"};
  for (size_t u = 0; u < 4; u++) {
    assert_string_equal(sys->unit[u].name, names[u]);
  }
  for (size_t u = 0; u < 2; u++) {
    const rc_unit_t *e = &sys->unit[u];
    assert_true(BOOST(*e).engine.rated_power_kw == 108.0 && BOOST(*e).engine.min_power_fraction == 0.25);
    assert_true(BOOST(*e).engine.critical_leak_area_m2 == 0.002 && BOOST(*e).engine.max_leak_area_m2 == 0.01);
    assert_true(BOOST(*e).engine.operating_hours == 3.5 && BOOST(*e).engine.vibration_points == 6);
    assert_true(BOOST(*e).c_p_mean == 1.4e-12 && BOOST(*e).c_p_sd == 2e-13);
    assert_true(BOOST(*e).c_n_mean == 1.2e-8 && BOOST(*e).c_n_sd == 2e-9);
    assert_true(BOOST(*e).leak_area_m2 == 0.0);
    const rc_unit_t *m = &sys->unit[2 + u];
    assert_true(ECC(*m).motor.rated_power_kw == 35.0 && ECC(*m).motor.failure_eccentricity == 10.0);
    assert_true(ECC(*m).motor.growth_base == 0.6);
    assert_true(ECC(*m).alpha_mean == 0.1 && ECC(*m).alpha_sd == 3e-3);
  }
  assert_true(ECC(sys->unit[2]).eccentricity == 2e-3 && ECC(sys->unit[3]).eccentricity == 1e-5);
  assert_int_equal(sys->configurations, 9);
  assert_string_equal(config_name(sys, 0), "E1/M1");
  assert_string_equal(config_name(sys, 8), "E1+E2/M1+M2");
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
    assert_true(m.demand[t].stage[0] == op.power_kw);
    assert_close(m.demand[t].stage[1], op.power_kw / 0.85 + 6.0, 1e-14, 0.0);
  }
}

static void dump_of_reference_parses_back_identically(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  assert_round_trip(&s);
  /* The dump lists the system: groups, kinds, units, M2's own eccentricity. */
  char *text = dump(&s);
  assert_non_null(strstr(text, "\n[system]\n"));
  assert_non_null(strstr(text, "\ngroups = engine, motor\n"));
  assert_non_null(strstr(text, "\nkind = boost_leak\n"));
  assert_non_null(strstr(text, "\nunits = E1, E2\n"));
  assert_non_null(strstr(text, "\n[motor.M2]\neccentricity = 1e-05\n"));
  assert_null(strstr(text, "[engine.E2]")); /* nothing differs from E1 */
  assert_null(strstr(text, "[configurations]"));
  assert_null(strstr(text, "[maintenance]"));
  assert_null(strstr(text, "[priors]"));
  free(text);
}

/* Many values changed, several needing all 17 digits, per-unit values, a
 * restriction, maintenance, and a mission of `steps` steps. */
static rc_scenario_t modified(size_t steps) {
  char text[4096];
  int n = snprintf(text, sizeof text, "[mission]\nspeeds_mps = 3");
  for (size_t t = 1; t < steps; t++) {
    n += snprintf(text + n, sizeof text - (size_t)n, ",%s%.17g", t % 6 ? " " : "\n  ",
                  3.0 + 0.0731 * (double)t + 1e-13 * (double)(t * t));
  }
  snprintf(text + n, sizeof text - (size_t)n,
           "\n[vessel]\nmass_kg = 150000.5\nkt_slope = 0.35\nwake_fraction = 0.10000000000000001\n"
           "[electrical]\nefficiency = 0.9\nhotel_load_kw = 7.25\n"
           "[engine]\nrated_power_kw = 123.456\nrel_tol = 1e-9\nabs_tol_m2 = 3e-13\n"
           "vibration_speed_rpm = 0.125, 300.125, 600.125, 900.125, 1200.125, 1500.125,\n"
           "  1800.125, 2100.125, 2400.125\n"
           "vibration_factor = 1, 0.5, 0.33333333333333331, 0.25, 0.2, 0.16666666666666666,\n"
           "  0.14285714285714285, 0.125, 0.1111111111111111\n"
           "c_p_mean = 1.7e-12\nc_p_sd = 3.3e-13\n"
           "[engine.E2]\nleak_area_m2 = 2.5e-4\nc_n_mean = 1.3e-8\n"
           "vibration_speed_rpm = 1500\nvibration_factor = 0.7\n"
           "[motor]\ngrowth_base = 0.55\nfailure_eccentricity = 12\n"
           "alpha_mean = 0.033333333333333333\neccentricity = 3e-3\n"
           "[motor.M2]\neccentricity = 0\nrated_power_kw = 40\n"
           "[configurations]\nforbidden = E2/M1, E1/M1+M2\n"
           "[maintenance]\nM1 = 2, 3-3\nE2 = 1-2\n");
  return parse_ok(text);
}

static void dump_of_modified_scenario_with_40_steps_parses_back_identically(void **state) {
  (void)state;
  rc_scenario_t s = modified(40);
  assert_int_equal(s.steps, 40);
  assert_true(s.speed_mps[5] == 3.0 + 0.0731 * 5.0 + 1e-13 * 25.0);
  assert_true(BOOST(s.system.unit[0]).engine.vibration_points == 9);
  assert_true(BOOST(s.system.unit[1]).engine.vibration_points == 1);
  assert_true(BOOST(s.system.unit[1]).engine.rated_power_kw == 123.456);
  assert_true(BOOST(s.system.unit[1]).leak_area_m2 == 2.5e-4);
  assert_true(ECC(s.system.unit[3]).motor.rated_power_kw == 40.0);
  assert_int_equal(s.system.configurations, 7);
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
  assert_non_null(strstr(text, "\n[engine.E2]\n"));
  assert_non_null(strstr(text, "\nM1 = 2-3\n"));
  free(text);
}

static void dump_of_longest_mission_parses_back_identically(void **state) {
  (void)state;
  rc_scenario_t s = modified(RC_MAX_STEPS);
  assert_int_equal(s.steps, RC_MAX_STEPS);
  assert_round_trip(&s);
  rc_scenario_t one = parse_ok("[mission]\nspeeds_mps = 5.25\n[engine]\n"
                               "vibration_speed_rpm = 1500\nvibration_factor = 0.7\n");
  assert_int_equal(one.steps, 1);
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
  rc_scenario_t s = modified(16);
  s.sea_states = s.sea_factors = 2; /* the dump leaves out an empty list */
  s.sea_state_weight[0] = s.sea_state_weight[1] = 1.0;
  s.sea_state_speed_factor[0] = 1.0;
  s.sea_state_speed_factor[1] = 1.1;
  char *speeds = dump(&s);
  /* the same with a demand mission on a chain of its own */
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_parse(&s,
                                     "[chain]\nstages = shaft, bus\nunits = kW, kW\n"
                                     "[engine]\ndelivers = bus\n"
                                     "[mission]\ndemands = 30, 40, 30, 40, 30, 40, 30, 40,\n"
                                     "  30, 40, 30, 40, 30, 40, 30, 40\ndemands_sd = 1\n"
                                     "sea_state_weights = 1, 2\nsea_state_demand_factors = 1, 1.2\n",
                                     &err),
                   RC_OK);
  char *demands = dump(&s);
  char *text = malloc(strlen(speeds) + strlen(demands) + 1);
  assert_non_null(text);
  strcat(strcpy(text, speeds), demands);
  free(speeds);
  free(demands);
  const size_t n = rc_scenario_key_count();
  assert_true(n >= 25); /* the fixed sections' keys; the kinds' are below */
  assert_null(rc_scenario_key_info(n));
  for (size_t i = 0; i < n; i++) {
    const rc_scenario_key_info_t *k = rc_scenario_key_info(i);
    assert_non_null(k);
    assert_true(k->section[0] && k->key[0] && k->unit[0] && k->meaning[0]);
    for (size_t j = 0; j < i; j++) {
      const rc_scenario_key_info_t *o = rc_scenario_key_info(j);
      assert_false(strcmp(o->section, k->section) == 0 && strcmp(o->key, k->key) == 0);
    }
    if (strcmp(k->key, "forbidden") == 0) {
      continue; /* the dump writes a restriction as its allowed list */
    }
    char header[64], line[80];
    snprintf(header, sizeof header, "\n[%s]\n", k->section);
    if (strcmp(k->section, "maintenance") == 0) {
      snprintf(line, sizeof line, "\nM1 = ");
    } else {
      snprintf(line, sizeof line, "\n%s = ", k->key);
    }
    /* in the speeds dump or the demand dump (a key of one form only, or
     * [chain] for a chain of its own) */
    int found = 0;
    for (const char *sec = strstr(text, header); sec != NULL && !found;
         sec = strstr(sec + 1, header)) {
      const char *next_sec = strstr(sec + 1, "\n[");
      const char *key = strstr(sec, line);
      found = key != NULL && (next_sec == NULL || key < next_sec);
    }
    if (!found) {
      fail_msg("key %s not under [%s] in the dumps", k->key, k->section);
    }
  }
  /* Every key of each group's kind, and the structure, in its section. */
  static const char *const group_keys[] = {"kind", "units", "delivers", "min_on_steps",
                                           "min_off_steps"};
  for (size_t g = 0; g < s.system.groups; g++) {
    const rc_kind_t *kind = s.system.group[g].kind;
    char header[64];
    snprintf(header, sizeof header, "\n[%s]\n", s.system.group[g].name);
    const char *sec = strstr(text, header);
    assert_non_null(sec);
    const char *next_sec = strstr(sec + 1, "\n[");
    for (size_t i = 0; i < kind->keys + 5; i++) {
      const char *name = i < kind->keys ? kind->key[i].name : group_keys[i - kind->keys];
      char line[80];
      snprintf(line, sizeof line, "\n%s = ", name);
      const char *key = strstr(sec, line);
      if (key == NULL || (next_sec != NULL && key > next_sec)) {
        fail_msg("key %s not under [%s] in the dump", name, s.system.group[g].name);
      }
    }
  }
  free(text);
}

/* --- Overrides of the reference --- */

static void overriding_one_key_changes_just_that_key(void **state) {
  (void)state;
  rc_scenario_t expected = reference();
  expected.system.stage[1].load = 9.0;
  rc_scenario_t got = parse_ok("[electrical]\nhotel_load_kw = 9\n");
  assert_same_scenario(&expected, &got);

  expected = reference();
  expected.vessel.mass_kg = 145001.0;
  got = parse_ok("; a comment\n# another\n\n[vessel]\n  mass_kg=145001  ; kg\n");
  assert_same_scenario(&expected, &got);

  /* A group default applies to every unit of the group. */
  expected = reference();
  ECC(expected.system.unit[2]).motor.rated_power_kw = 40.0;
  ECC(expected.system.unit[3]).motor.rated_power_kw = 40.0;
  got = parse_ok("[motor]\nrated_power_kw = 40\n"); /* not the engine's key of that name */
  assert_same_scenario(&expected, &got);

  /* A unit section overrides one unit, whatever the order of the sections. */
  expected = reference();
  BOOST(expected.system.unit[0]).leak_area_m2 = 1e-4;
  BOOST(expected.system.unit[1]).leak_area_m2 = 2e-4;
  BOOST(expected.system.unit[1]).c_p_sd = 1e-13;
  got = parse_ok(
      "[engine.E2]\nleak_area_m2 = 2e-4\nc_p_sd = 1e-13\n[engine]\nleak_area_m2 = 1e-4\n");
  assert_same_scenario(&expected, &got);

  expected = reference();
  ECC(expected.system.unit[2]).eccentricity = 0.5;
  ECC(expected.system.unit[3]).eccentricity = 0.25;
  got = parse_ok("[motor]\neccentricity = 0.5\n[motor.M2]\neccentricity = 0.25\n");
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

/* Uncertain demand: one sd for every step, one per step, or a fraction,
 * into the mission; the dump reads back identically. */
static void speed_standard_deviations_reach_the_mission(void **state) {
  (void)state;
  rc_scenario_t got = parse_ok("[mission]\nspeeds_mps = 4, 5, 6\nspeeds_sd_mps = 0.1, 0,\n 0.3\n");
  rc_mission_t m;
  assert_int_equal(rc_scenario_mission(&got, &m), RC_OK);
  assert_true(m.speed_sd_mps[0] == 0.1 && m.speed_sd_mps[1] == 0.0 && m.speed_sd_mps[2] == 0.3);
  assert_true(m.demand_bound[2].stage[0] > m.demand[2].stage[0]);
  assert_memory_equal(&m.demand_bound[1], &m.demand[1], sizeof m.demand[1]);
  assert_round_trip(&got);
  got = parse_ok("[mission]\nspeeds_sd_mps = 0.25\n");
  assert_int_equal(rc_scenario_mission(&got, &m), RC_OK);
  for (size_t t = 0; t < m.steps; t++) {
    assert_true(m.speed_sd_mps[t] == 0.25);
  }
  got = parse_ok("[mission]\nspeed_sd_fraction = 0.05\n");
  assert_int_equal(rc_scenario_mission(&got, &m), RC_OK);
  for (size_t t = 0; t < m.steps; t++) {
    assert_true(m.speed_sd_mps[t] == 0.05 * m.speed_mps[t]);
  }
  assert_round_trip(&got);
  rc_scenario_t ref = reference();
  assert_int_equal(rc_scenario_mission(&ref, &m), RC_OK);
  assert_false(rc_mission_uncertain(&m, 0));
}

/* Sea states: weights and factors into the mission (with its normalised
 * probabilities); the dump reads back identically, and leaves them out
 * when there are none. */
static void sea_states_reach_the_mission(void **state) {
  (void)state;
  rc_scenario_t got = parse_ok("[mission]\nsea_state_weights = 0.6, 0.3,\n  0.1\n"
                               "sea_state_speed_factors = 1, 1.06, 1.12\n");
  assert_int_equal(got.sea_states, 3);
  rc_mission_t m;
  assert_int_equal(rc_scenario_mission(&got, &m), RC_OK);
  assert_int_equal(m.sea_states, 3);
  assert_true(m.sea_factor[2] == 1.12 && m.sea_weight[1] == 0.3);
  assert_close(m.sea_cdf[0], 0.6, 1e-15, 0.0);
  assert_true(m.sea_cdf[2] == 1.0);
  assert_true(rc_mission_uncertain(&m, 0) && m.speed_sd_mps[0] == 0.0);
  assert_round_trip(&got);
  char *text = dump(&got);
  assert_non_null(strstr(text, "sea_state_speed_factors = 1, 1.06, 1.12\n"));
  free(text);
  rc_scenario_t ref = reference();
  text = dump(&ref);
  assert_null(strstr(text, "sea_state"));
  free(text);
  got = parse_ok("[mission]\nsea_state_weights = 5\nsea_state_speed_factors = 3\n");
  assert_int_equal(rc_scenario_mission(&got, &m), RC_OK);
  assert_true(m.sea_states == 1 && m.sea_cdf[0] == 1.0);
}

static void overriding_both_vibration_lists_changes_the_table_length(void **state) {
  (void)state;
  rc_scenario_t got =
      parse_ok("[engine]\nvibration_speed_rpm = 0, 1000, 2000\nvibration_factor = 0, 0.5, 1\n");
  for (size_t u = 0; u < 2; u++) {
    const rc_engine_params_t *e = &BOOST(got.system.unit[u]).engine;
    assert_int_equal(e->vibration_points, 3);
    assert_true(e->vibration_speed_rpm[1] == 1000.0 && e->vibration_factor[2] == 1.0);
    assert_true(e->vibration_speed_rpm[3] == 0.0); /* no stale rows */
  }
  /* A same-length override of one list keeps the other. */
  got = parse_ok("[engine]\nvibration_factor = 0, 0.2, 0.4, 0.2, 0.6, 1.1\n");
  assert_int_equal(BOOST(got.system.unit[1]).engine.vibration_points, 6);
  assert_true(BOOST(got.system.unit[1]).engine.vibration_factor[5] == 1.1);
  assert_true(BOOST(got.system.unit[1]).engine.vibration_speed_rpm[5] == 2500.0);
  /* One unit's own table. */
  got = parse_ok("[engine.E2]\nvibration_speed_rpm = 0, 2500\nvibration_factor = 0, 1\n");
  assert_int_equal(BOOST(got.system.unit[0]).engine.vibration_points, 6);
  assert_int_equal(BOOST(got.system.unit[1]).engine.vibration_points, 2);
}

/* --- Other systems --- */

static const char three_gensets[] =
    "[system]\ngroups = generator, motor\n"
    "[generator]\nkind = boost_leak\nunits = G1, G2, G3\nrated_power_kw = 108\n"
    "[generator.G3]\nrated_power_kw = 60\n"
    "[motor]\nkind = eccentricity\nunits = M1, M2\n"
    "[motor.M2]\neccentricity = 1e-5\n";

static void three_gensets_and_two_motors_give_21_configurations(void **state) {
  (void)state;
  rc_scenario_t s = parse_ok(three_gensets);
  const rc_system_t *sys = &s.system;
  assert_int_equal(sys->groups, 2);
  assert_string_equal(sys->group[0].name, "generator");
  assert_int_equal(sys->group[0].units, 3);
  assert_int_equal(sys->units, 5);
  assert_int_equal(sys->state_dim, 5);
  assert_int_equal(sys->param_dim, 3 * 2 + 2);
  assert_int_equal(sys->configurations, 21);
  assert_string_equal(config_name(sys, 0), "G1/M1");
  assert_string_equal(config_name(sys, 20), "G1+G2+G3/M1+M2");
  assert_int_equal(rc_system_standard(sys), 20);
  /* Ratings per unit; the rest from the reference's E1 and M1. */
  assert_true(BOOST(sys->unit[0]).engine.rated_power_kw == 108.0);
  assert_true(BOOST(sys->unit[1]).engine.rated_power_kw == 108.0);
  assert_true(BOOST(sys->unit[2]).engine.rated_power_kw == 60.0);
  const rc_scenario_t ref_scenario = reference();
  const rc_system_t *ref = &ref_scenario.system;
  for (size_t u = 0; u < 3; u++) {
    rc_unit_t expected = ref->unit[0];
    BOOST(expected).engine.rated_power_kw = BOOST(sys->unit[u]).engine.rated_power_kw;
    snprintf(expected.name, sizeof expected.name, "G%zu", u + 1);
    expected.state_dim = u;
    expected.param_dim = 2 * u;
    assert_same_unit(&expected, &sys->unit[u]);
  }
  assert_true(ECC(sys->unit[3]).eccentricity == 2e-3 && ECC(sys->unit[4]).eccentricity == 1e-5);
  assert_int_equal(sys->unit[3].param_dim, 6);
  assert_int_equal(rc_scenario_validate(&s, NULL), RC_OK);
  assert_round_trip(&s);
}

static void a_group_section_alone_can_change_its_units(void **state) {
  (void)state;
  /* Without [system] groups, the reference's groups; [engine] gets a third
   * unit, so the configurations are enumerated anew; the motors keep theirs. */
  rc_scenario_t s = parse_ok("[engine]\nunits = E1, E2, E3\n");
  assert_int_equal(s.system.units, 5);
  assert_int_equal(s.system.configurations, 21);
  assert_string_equal(s.system.unit[2].name, "E3");
  assert_true(ECC(s.system.unit[4]).eccentricity == 1e-5);
  assert_round_trip(&s);
}

static void allowed_list_keeps_only_those_configurations_in_list_order(void **state) {
  (void)state;
  rc_scenario_t s =
      parse_ok("[configurations]\nallowed = E1+E2/M1+M2, E1/M2,\n   E2 / M1 + M2 ; three\n");
  const rc_system_t *sys = &s.system;
  assert_int_equal(sys->configurations, 3);
  assert_string_equal(config_name(sys, 0), "E1/M2");
  assert_string_equal(config_name(sys, 1), "E2/M1+M2");
  assert_string_equal(config_name(sys, 2), "E1+E2/M1+M2");
  assert_int_equal(rc_system_standard(sys), 2);
  assert_round_trip(&s);
}

static void forbidden_list_drops_those_configurations(void **state) {
  (void)state;
  rc_scenario_t s = parse_ok("[configurations]\nforbidden = E2/M1, E1+E2/M1\n");
  const rc_system_t *sys = &s.system;
  assert_int_equal(sys->configurations, 7);
  for (size_t c = 0; c < sys->configurations; c++) {
    assert_string_not_equal(config_name(sys, c), "E2/M1");
    assert_string_not_equal(config_name(sys, c), "E1+E2/M1");
  }
  assert_string_equal(config_name(sys, 3), "E2/M2");
  assert_round_trip(&s);
}

static void maintenance_takes_a_unit_out_of_service_on_its_steps(void **state) {
  (void)state;
  rc_scenario_t s = parse_ok("[maintenance]\nM2 = 5-6\nE1 = 1, 3,\n  16\n");
  const rc_system_t *sys = &s.system;
  assert_true(sys->maintenance[3] == ((uint64_t)1 << 4 | (uint64_t)1 << 5));
  assert_true(sys->maintenance[0] == ((uint64_t)1 | (uint64_t)1 << 2 | (uint64_t)1 << 15));
  assert_true(sys->maintenance[1] == 0 && sys->maintenance[2] == 0);
  const int standard = rc_system_standard(sys);
  assert_int_equal(standard, 8);
  assert_false(rc_system_allowed(sys, (size_t)standard, 4)); /* step 5 */
  assert_true(rc_system_allowed(sys, (size_t)standard, 6));  /* step 7 */
  int e2_m1 = -1;
  assert_int_equal(rc_system_configuration_parse(sys, "E2/M1", &e2_m1), RC_OK);
  assert_true(rc_system_allowed(sys, (size_t)e2_m1, 4));
  assert_round_trip(&s);
}

static void restricted_reference_example_forbids_e2_m1_and_rests_m2(void **state) {
  (void)state;
  rc_scenario_t s = parse_ok("[configurations]\nforbidden = E2/M1\n[maintenance]\nM2 = 5-6\n");
  assert_int_equal(s.system.configurations, 8);
  int c = 0;
  assert_int_equal(rc_system_configuration_parse(&s.system, "E2/M1", &c), RC_E_NOT_FOUND);
  uint16_t list[RC_MAX_CONFIGURATIONS];
  assert_int_equal(rc_system_allowed_list(&s.system, 4, list), 2); /* E1/M1, E1+E2/M1 */
  assert_round_trip(&s);
}

static void a_mission_no_configuration_can_meet_is_not_an_error(void **state) {
  (void)state;
  rc_scenario_t s = parse_ok("[engine]\nrated_power_kw = 1\n[motor]\nrated_power_kw = 1\n");
  assert_true(BOOST(s.system.unit[0]).engine.rated_power_kw == 1.0);
  assert_int_equal(rc_scenario_validate(&s, NULL), RC_OK);
}

static void long_configuration_names_are_wrapped_and_read_back(void **state) {
  (void)state;
  /* Four groups of two units with 15-character names: the name of a
   * configuration is 127 characters, longer than a dumped line. */
  rc_scenario_t s = parse_ok(
      "[system]\ngroups = gen_a, gen_b, mot_a, mot_b\n"
      "[gen_a]\nkind = boost_leak\nunits = generator_aaaa1, generator_aaaa2\n"
      "[gen_b]\nkind = boost_leak\nunits = generator_bbbb1, generator_bbbb2\n"
      "[mot_a]\nkind = eccentricity\nunits = motor_aaaaaaaa1, motor_aaaaaaaa2\n"
      "[mot_b]\nkind = eccentricity\nunits = motor_bbbbbbbb1, motor_bbbbbbbb2\n"
      "[configurations]\nforbidden = generator_aaaa1/generator_bbbb1/motor_aaaaaaaa1/\n"
      "  motor_bbbbbbbb1\n");
  assert_int_equal(s.system.configurations, 80);
  char *text = dump(&s);
  assert_non_null(strstr(text, "+\n    "));
  free(text);
  assert_round_trip(&s);
}

/* --- Errors --- */

typedef struct {
  const char *what;
  const char *text;
  rc_status_t status;
  int line; /* -1: any */
  const char *section;
  const char *key;
} bad_case_t;

/* Every case starts with a valid override, so "unchanged" also means that
 * the good lines before the error were not applied. */
#define OK_PREFIX "[electrical]\nhotel_load_kw = 9\n"
#define MOTORS "[motor]\nkind = eccentricity\nunits = M1, M2\n"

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
    {"inf", OK_PREFIX "[engine.E2]\nrated_power_kw = inf\n", RC_E_PARSE, 4, "engine.E2",
     "rated_power_kw"},
    {"-infinity", OK_PREFIX "[vessel]\nkt_slope = -infinity\n", RC_E_PARSE, 4, "vessel",
     "kt_slope"},
    {"overflow to inf", OK_PREFIX "[vessel]\nmass_kg = 1e999\n", RC_E_PARSE, 4, "vessel",
     "mass_kg"},
    {"negative area", OK_PREFIX "[vessel]\nwetted_area_m2 = -1\n", RC_E_INVALID_ARG, 4, "vessel",
     "wetted_area_m2"},
    {"negative power", OK_PREFIX "[engine]\nrated_power_kw = -108\n", RC_E_INVALID_ARG, 4,
     "engine", "rated_power_kw"},
    {"negative prior mean", OK_PREFIX "[engine]\nc_p_mean = -1.4e-12\n", RC_E_INVALID_ARG, 4,
     "engine", "c_p_mean"},
    {"negative speed in a list", OK_PREFIX "[mission]\nspeeds_mps = 4.4, -5\n",
     RC_E_INVALID_ARG, 4, "mission", "speeds_mps"},
    {"negative speed sd", OK_PREFIX "[mission]\nspeeds_sd_mps = -0.1\n", RC_E_INVALID_ARG, 4,
     "mission", "speeds_sd_mps"},
    {"speed sd above the largest speed", OK_PREFIX "[mission]\nspeeds_sd_mps = 51\n",
     RC_E_INVALID_ARG, 4, "mission", "speeds_sd_mps"},
    {"speed sd fraction above 1", OK_PREFIX "[mission]\nspeed_sd_fraction = 1.5\n",
     RC_E_INVALID_ARG, 4, "mission", "speed_sd_fraction"},
    {"speed sd list of another length", OK_PREFIX "[mission]\nspeeds_sd_mps = 0.1, 0.2\n",
     RC_E_INVALID_ARG, 0, "mission", "speeds_sd_mps"},
    {"speed sd list longer after the speeds shrink",
     OK_PREFIX "[mission]\nspeeds_mps = 5, 5\nspeeds_sd_mps = 0.1, 0.2, 0.3\n", RC_E_INVALID_ARG,
     0, "mission", "speeds_sd_mps"},
    {"speed sd as a list and a fraction",
     OK_PREFIX "[mission]\nspeeds_sd_mps = 0.2\nspeed_sd_fraction = 0.1\n", RC_E_INVALID_ARG, 0,
     "mission", "speed_sd_fraction"},
    {"sea-state weight 0", OK_PREFIX "[mission]\nsea_state_weights = 1, 0\n",
     RC_E_INVALID_ARG, 4, "mission", "sea_state_weights"},
    {"negative sea-state weight", OK_PREFIX "[mission]\nsea_state_weights = -0.5\n",
     RC_E_INVALID_ARG, 4, "mission", "sea_state_weights"},
    {"sea-state weight above 1e6", OK_PREFIX "[mission]\nsea_state_weights = 2e6\n",
     RC_E_INVALID_ARG, 4, "mission", "sea_state_weights"},
    {"NaN sea-state weight", OK_PREFIX "[mission]\nsea_state_weights = nan\n", RC_E_PARSE, 4,
     "mission", "sea_state_weights"},
    {"sea-state factor 0", OK_PREFIX "[mission]\nsea_state_speed_factors = 0\n",
     RC_E_INVALID_ARG, 4, "mission", "sea_state_speed_factors"},
    {"sea-state factor above 3", OK_PREFIX "[mission]\nsea_state_speed_factors = 3.5\n",
     RC_E_INVALID_ARG, 4, "mission", "sea_state_speed_factors"},
    {"nine sea states", OK_PREFIX "[mission]\nsea_state_weights = 1, 1, 1, 1, 1, 1, 1, 1, 1\n",
     RC_E_INVALID_ARG, 4, "mission", "sea_state_weights"},
    {"sea-state weights without factors", OK_PREFIX "[mission]\nsea_state_weights = 1, 2\n",
     RC_E_INVALID_ARG, 0, "mission", "sea_state_speed_factors"},
    {"more sea-state factors than weights",
     OK_PREFIX "[mission]\nsea_state_weights = 1\nsea_state_speed_factors = 1, 1.1\n",
     RC_E_INVALID_ARG, 0, "mission", "sea_state_speed_factors"},
    {"negative initial eccentricity", OK_PREFIX "[motor.M2]\neccentricity = -1e-5\n",
     RC_E_INVALID_ARG, 4, "motor.M2", "eccentricity"},
    {"zero efficiency", OK_PREFIX "[motor]\ngrowth_base = 0.5\n[electrical]\nefficiency = 0\n",
     RC_E_INVALID_ARG, 6, "electrical", "efficiency"},
    {"thrust deduction of one", OK_PREFIX "[vessel]\nthrust_deduction = 1\n", RC_E_INVALID_ARG,
     4, "vessel", "thrust_deduction"},
    {"list for a scalar", OK_PREFIX "[vessel]\nmass_kg = 1, 2\n", RC_E_INVALID_ARG, 4, "vessel",
     "mass_kg"},
    {"vibration_factor longer than speeds",
     OK_PREFIX "[engine]\nrated_power_kw = 100\nvibration_factor = 0, 0.1, 0.3, 0.1, 0.5, 1, 2\n",
     RC_E_INVALID_ARG, 5, "engine", "vibration_factor"},
    {"vibration_factor shorter than speeds", OK_PREFIX "[engine]\nvibration_factor = 0, 0.5, 1\n",
     RC_E_INVALID_ARG, 4, "engine", "vibration_factor"},
    {"a unit's vibration_speed_rpm shorter than the group's factors",
     OK_PREFIX "[engine.E1]\nvibration_speed_rpm = 0, 1\n", RC_E_INVALID_ARG, 4, "engine.E1",
     "vibration_speed_rpm"},
    {"vibration speeds not increasing",
     OK_PREFIX "[engine]\nvibration_speed_rpm = 0, 800, 700, 1800, 2000, 2500\n",
     RC_E_INVALID_ARG, 4, "engine", "vibration_speed_rpm"},
    {"key given twice", OK_PREFIX "[vessel]\nmass_kg = 145000\nkt_slope = 0.364\nmass_kg = 1\n",
     RC_E_PARSE, 6, "vessel", "mass_kg"},
    {"key given twice in a repeated section",
     OK_PREFIX "[vessel]\nmass_kg = 1\n[motor]\ngrowth_base = 0.6\n[vessel]\nmass_kg = 2\n",
     RC_E_PARSE, 8, "vessel", "mass_kg"},
    {"unit key given twice",
     OK_PREFIX "[motor.M1]\neccentricity = 1\n[motor.M1]\neccentricity = 2\n", RC_E_PARSE, 6,
     "motor.M1", "eccentricity"},
    {"syntax error line", OK_PREFIX "[vessel]\nmass_kg = 1\nthis line has no equals sign\n",
     RC_E_PARSE, 5, "", ""},
    {"unclosed section header", OK_PREFIX "[vessel\nmass_kg = 1\n", RC_E_PARSE, 3, "", ""},
    {"syntax error before an unknown key", OK_PREFIX "[vessel]\nfoo bar\n[engine]\nbogus = 1\n",
     RC_E_PARSE, 4, "", ""},
    {"list ending with a comma", OK_PREFIX "[mission]\nspeeds_mps = 4, 5,\n", RC_E_PARSE, 0,
     "mission", "speeds_mps"},
    {"list not continued", OK_PREFIX "[mission]\nspeeds_mps = 4, 5,\n[vessel]\nmass_kg = 1\n",
     RC_E_PARSE, 6, "vessel", "mass_kg"},
    {"line too long", NULL, RC_E_PARSE, 4, "", ""},                            /* built below */
    {"65 mission steps", NULL, RC_E_INVALID_ARG, 16, "mission", "speeds_mps"}, /* built below */
    /* The old sections. */
    {"old [priors] section", OK_PREFIX "[priors]\nc_p_mean = 1.4e-12\n", RC_E_UNKNOWN_KEY, 4,
     "priors", "c_p_mean"},
    {"old [initial] section", OK_PREFIX "[initial]\neccentricity = 0.002, 1e-5\n",
     RC_E_UNKNOWN_KEY, 4, "initial", "eccentricity"},
    /* Units and groups. */
    {"unit section for a unit that does not exist", OK_PREFIX "[engine.E3]\nrated_power_kw = 60\n",
     RC_E_INVALID_ARG, 4, "engine.E3", "rated_power_kw"},
    {"unit section of another group's unit", OK_PREFIX "[engine.M1]\nrated_power_kw = 60\n",
     RC_E_INVALID_ARG, 4, "engine.M1", "rated_power_kw"},
    {"unit section of an unknown group", OK_PREFIX "[generator.G1]\nrated_power_kw = 60\n",
     RC_E_UNKNOWN_KEY, 4, "generator.G1", "rated_power_kw"},
    {"group-wide key in a unit section", OK_PREFIX "[engine.E2]\noperating_hours = 3\n",
     RC_E_INVALID_ARG, 4, "engine.E2", "operating_hours"},
    {"units in a unit section", OK_PREFIX "[engine.E2]\nunits = E2\n", RC_E_INVALID_ARG, 4,
     "engine.E2", "units"},
    {"kind in a unit section", OK_PREFIX "[motor.M1]\nkind = eccentricity\n", RC_E_INVALID_ARG, 4,
     "motor.M1", "kind"},
    {"key of another kind", OK_PREFIX "[motor]\nleak_area_m2 = 0\n", RC_E_UNKNOWN_KEY, 4,
     "motor", "leak_area_m2"},
    {"unknown kind", OK_PREFIX "[engine]\nkind = diesel\n", RC_E_INVALID_ARG, 4, "engine", "kind"},
    {"group with no units",
     OK_PREFIX "[system]\ngroups = engine, motor\n[engine]\nkind = boost_leak\nunits =\n" MOTORS,
     RC_E_INVALID_ARG, 7, "engine", "units"},
    {"group with 9 units",
     OK_PREFIX "[system]\ngroups = engine, motor\n[engine]\nkind = boost_leak\n"
               "units = A1, A2, A3, A4, A5, A6, A7, A8, A9\n" MOTORS,
     RC_E_INVALID_ARG, 7, "engine", "units"},
    {"group without kind after [system] groups",
     OK_PREFIX "[system]\ngroups = gen, motor\n[gen]\nunits = G1\n" MOTORS, RC_E_INVALID_ARG, 4,
     "gen", "kind"},
    {"group without units after [system] groups",
     OK_PREFIX "[system]\ngroups = gen, motor\n[gen]\nkind = boost_leak\n" MOTORS,
     RC_E_INVALID_ARG, 4, "gen", "units"},
    {"group without a section", OK_PREFIX "[system]\ngroups = pump\n",
     RC_E_INVALID_ARG, 4, "pump", "kind"},
    {"five groups", OK_PREFIX "[system]\ngroups = a, b, c, d, e\n", RC_E_INVALID_ARG, 4, "system",
     "groups"},
    {"group named like a section", OK_PREFIX "[system]\ngroups = vessel, motor\n",
     RC_E_INVALID_ARG, 4, "system", "groups"},
    {"group named twice", OK_PREFIX "[system]\ngroups = motor, motor\n", RC_E_INVALID_ARG, 4,
     "system", "groups"},
    {"other key in [system]", OK_PREFIX "[system]\nunits = 3\n", RC_E_UNKNOWN_KEY, 4, "system",
     "units"},
    {"invalid unit name", OK_PREFIX "[engine]\nunits = E1, E 2\n", RC_E_PARSE, 4, "engine",
     "units"},
    {"unit name too long", OK_PREFIX "[engine]\nunits = E1, E234567890123456\n", RC_E_PARSE, 4,
     "engine", "units"},
    {"unit in two groups",
     OK_PREFIX "[system]\ngroups = engine, motor\n[engine]\nkind = boost_leak\nunits = E1, M1\n"
               MOTORS,
     RC_E_INVALID_ARG, 10, "motor", "units"},
    {"17 units",
     OK_PREFIX "[system]\ngroups = a, b, c\n[a]\nkind = boost_leak\nunits = A1, A2, A3, A4, A5, "
               "A6, A7, A8\n[b]\nkind = eccentricity\nunits = B1, B2, B3, B4, B5, B6, B7, B8\n"
               "[c]\nkind = eccentricity\nunits = C1\n",
     RC_E_INVALID_ARG, 13, "c", "units"},
    {"more than 1024 configurations",
     OK_PREFIX "[engine]\nunits = A1, A2, A3, A4, A5, A6, A7, A8\n[motor]\nunits = M1, M2, M3\n",
     RC_E_INVALID_ARG, 6, "motor", "units"},
    /* Configurations. */
    {"configuration naming an unknown unit",
     OK_PREFIX "[configurations]\nforbidden = E1/M1, E3/M1\n", RC_E_INVALID_ARG, 4,
     "configurations", "forbidden"},
    {"configuration with groups out of order", OK_PREFIX "[configurations]\nallowed = M1/E1\n",
     RC_E_INVALID_ARG, 4, "configurations", "allowed"},
    {"configuration missing a group", OK_PREFIX "[configurations]\nallowed = E1+E2\n",
     RC_E_INVALID_ARG, 4, "configurations", "allowed"},
    {"empty configuration entry", OK_PREFIX "[configurations]\nallowed = E1/M1,, E2/M2\n",
     RC_E_PARSE, 4, "configurations", "allowed"},
    {"allowed and forbidden",
     OK_PREFIX "[configurations]\nallowed = E1/M1\nforbidden = E2/M2\n", RC_E_INVALID_ARG, 5,
     "configurations", "forbidden"},
    {"every configuration forbidden",
     OK_PREFIX "[configurations]\nforbidden = E1/M1, E1/M2, E1/M1+M2, E2/M1, E2/M2,\n"
               "  E2/M1+M2, E1+E2/M1, E1+E2/M2, E1+E2/M1+M2\n",
     RC_E_INVALID_ARG, 4, "configurations", "forbidden"},
    {"configuration list ending with '+'", OK_PREFIX "[configurations]\nallowed = E1+\n",
     RC_E_PARSE, 0, "configurations", "allowed"},
    {"unknown key in [configurations]", OK_PREFIX "[configurations]\nonly = E1/M1\n",
     RC_E_UNKNOWN_KEY, 4, "configurations", "only"},
    /* Maintenance. */
    {"maintenance of an unknown unit", OK_PREFIX "[maintenance]\nM3 = 2\n", RC_E_INVALID_ARG, 4,
     "maintenance", "M3"},
    {"maintenance on step 0", OK_PREFIX "[maintenance]\nM2 = 0-2\n", RC_E_INVALID_ARG, 4,
     "maintenance", "M2"},
    {"maintenance past the mission", OK_PREFIX "[maintenance]\nM2 = 15-17\n", RC_E_INVALID_ARG, 4,
     "maintenance", "M2"},
    {"maintenance past the mission shortened in the same file",
     OK_PREFIX "[maintenance]\nM2 = 4\n[mission]\nspeeds_mps = 5, 5, 5\n", RC_E_INVALID_ARG, 4,
     "maintenance", "M2"},
    {"maintenance past 64 steps", OK_PREFIX "[maintenance]\nM2 = 65\n", RC_E_INVALID_ARG, 4,
     "maintenance", "M2"},
    {"malformed maintenance window", OK_PREFIX "[maintenance]\nM2 = 2 to 3\n", RC_E_PARSE, 4,
     "maintenance", "M2"},
    {"empty maintenance range", OK_PREFIX "[maintenance]\nM2 = 5-3\n", RC_E_INVALID_ARG, 4,
     "maintenance", "M2"},
    {"no allowed configuration on a step", OK_PREFIX "[maintenance]\nM1 = 3\nM2 = 2-4\n",
     RC_E_INVALID_ARG, 5, "maintenance", "M2"},
    {"no allowed configuration left by forbidden and maintenance",
     OK_PREFIX "[maintenance]\nE1 = 7\n[configurations]\nforbidden = E2/M1, E2/M2, E2/M1+M2\n",
     RC_E_INVALID_ARG, 4, "maintenance", "E1"},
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
  if ((c->line >= 0 && err.line != c->line) || err.line < 0 ||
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

static void old_sections_are_refused_with_where_their_keys_live(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_parse(&s, "[priors]\nalpha_mean = 0.1\n", &err), RC_E_UNKNOWN_KEY);
  assert_non_null(strstr(err.message, "group's section"));
  assert_int_equal(rc_scenario_parse(&s, "[initial]\nleak_area_m2 = 0, 0\n", &err),
                   RC_E_UNKNOWN_KEY);
  assert_non_null(strstr(err.message, "leak_area_m2"));
}

static void validate_rejects_inconsistent_systems_built_in_code(void **state) {
  (void)state;
  rc_scenario_error_t err;
  rc_scenario_t s = reference();
  BOOST(s.system.unit[1]).engine.operating_hours = 4.0; /* group-wide, must agree */
  assert_int_equal(rc_scenario_validate(&s, &err), RC_E_INVALID_ARG);
  assert_string_equal(err.section, "engine");
  assert_string_equal(err.key, "operating_hours");
  s = reference();
  s.system.maintenance[2] = (uint64_t)1 << 20; /* past the 16 steps */
  assert_int_equal(rc_scenario_validate(&s, &err), RC_E_INVALID_ARG);
  assert_string_equal(err.key, "M1");
  s = reference();
  BOOST(s.system.unit[1]).engine.vibration_speed_rpm[2] = 100.0;
  assert_int_equal(rc_scenario_validate(&s, &err), RC_E_INVALID_ARG);
  assert_string_equal(err.section, "engine.E2");
  assert_string_equal(err.key, "vibration_speed_rpm");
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

/* --- scenarios/ --- */

static char *read_text(const char *path) {
  char *buf = malloc(1u << 20);
  assert_non_null(buf);
  unit_read_text(path, buf, 1u << 20);
  return buf;
}

static rc_scenario_t parse_file(const char *name) {
  char path[1024];
  snprintf(path, sizeof path, "%s/scenarios/%s", RECONF_SOURCE_DIR, name);
  char *text = read_text(path);
  rc_scenario_t s = reference();
  rc_scenario_error_t err;
  const rc_status_t st = rc_scenario_parse(&s, text, &err);
  free(text);
  if (st != RC_OK) {
    fail_msg("scenarios/%s:%d: [%s] %s: %s", name, err.line, err.section, err.key, err.message);
  }
  return s;
}

static void every_example_in_scenarios_parses(void **state) {
  (void)state;
  char path[1024];
  snprintf(path, sizeof path, "%s/scenarios", RECONF_SOURCE_DIR);
  DIR *dir = opendir(path);
  assert_non_null(dir);
  size_t files = 0;
  for (struct dirent *e; (e = readdir(dir)) != NULL;) {
    const size_t len = strlen(e->d_name);
    if (len > 4 && strcmp(e->d_name + len - 4, ".ini") == 0) {
      rc_scenario_t s = parse_file(e->d_name);
      assert_int_equal(rc_scenario_validate(&s, NULL), RC_OK);
      assert_round_trip(&s);
      files++;
    }
  }
  closedir(dir);
  assert_true(files >= 4);
}

static void reference_example_is_the_built_in_scenario(void **state) {
  (void)state;
  rc_scenario_t expected = reference();
  rc_scenario_t got = parse_file("reference.ini");
  assert_same_scenario(&expected, &got);
}

static void the_examples_describe_their_systems(void **state) {
  (void)state;
  rc_scenario_t s = parse_file("three_gensets.ini");
  assert_int_equal(s.system.configurations, 21);
  assert_true(BOOST(s.system.unit[2]).engine.rated_power_kw == 60.0);
  rc_scenario_t g = parse_ok(three_gensets);
  assert_same_scenario(&g, &s);

  s = parse_file("reference_restricted.ini");
  rc_scenario_t r = parse_ok("[configurations]\nforbidden = E2/M1\n[maintenance]\nM2 = 5-6\n");
  assert_same_scenario(&r, &s);

  s = parse_file("three_motors.ini");
  assert_int_equal(s.system.group[1].units, 3);
  assert_int_equal(s.system.configurations, 21);
  assert_true(ECC(s.system.unit[2]).motor.rated_power_kw == 35.0);
  assert_true(ECC(s.system.unit[4]).motor.rated_power_kw == 20.0);
  assert_true(ECC(s.system.unit[2]).eccentricity == 2e-3 && ECC(s.system.unit[4]).eccentricity == 1e-5);
}

/* In-range values the models cannot take are refused at load, with the key
 * (and its line) named: the limits, and the model check at the extremes. */
static void values_that_break_the_models_are_refused_with_the_key(void **state) {
  (void)state;
  static const struct {
    const char *text, *section, *key;
    int line;
  } cases[] = {
      {"[engine]\nboost_pressure_pa = 1e300\n", "engine", "boost_pressure_pa", 2},
      {"[engine]\noperating_hours = 1e300\n", "engine", "operating_hours", 2},
      {"[engine]\noperating_hours = 1e-300\n", "engine", "operating_hours", 2},
      {"[engine]\nambient_pressure_pa = 1e-30\n", "engine", "ambient_pressure_pa", 2},
      {"[engine]\nc_p_mean = 1e30\n", "engine", "c_p_mean", 2},
      {"[engine.E2]\nc_n_sd = 1e30\n", "engine.E2", "c_n_sd", 2},
      {"[vessel]\nair_resistance_coeff = 1e300\n", "vessel", "air_resistance_coeff", 2},
      {"[vessel]\nkp_intercept = 1e-30\n", "vessel", "kp_intercept", 2},
      {"[vessel]\npropellers = 1e-300\n", "vessel", "propellers", 2},
      {"[motor]\ngrowth_base = 1e30\n", "motor", "growth_base", 2},
      {"[mission]\nspeeds_mps = 4, 1e6\n", "mission", "speeds_mps", 2},
      /* within every limit, but the vessel model gives a negative power */
      {"[vessel]\n\nkt_slope = 1e-7\n", "vessel", "kt_slope", 3},
  };
  rc_scenario_t s, before;
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    rc_scenario_default(&s);
    before = s;
    rc_scenario_error_t err;
    assert_int_equal(rc_scenario_parse(&s, cases[i].text, &err), RC_E_INVALID_ARG);
    assert_string_equal(err.section, cases[i].section);
    assert_string_equal(err.key, cases[i].key);
    assert_int_equal(err.line, cases[i].line);
    assert_memory_equal(&s, &before, sizeof s);
  }
  /* The limits themselves are usable values. */
  static const char *const edges[] = {
      "[engine]\nboost_pressure_pa = 1e7\n", "[engine]\noperating_hours = 1e4\n",
      "[engine]\noperating_hours = 1e-6\n",  "[engine]\noperating_hours = 0\n",
      "[engine]\nc_p_mean = 1e-8\n",         "[motor]\ngrowth_base = 10\n",
      "[vessel]\nmass_kg = 1e10\n",
  };
  for (size_t i = 0; i < sizeof edges / sizeof edges[0]; i++) {
    rc_scenario_default(&s);
    rc_scenario_error_t err;
    assert_int_equal(rc_scenario_parse(&s, edges[i], &err), RC_OK);
  }
  /* A scenario built in code is checked the same way. */
  rc_scenario_default(&s);
  BOOST(s.system.unit[0]).engine.boost_pressure_pa = 1e300;
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_validate(&s, &err), RC_E_INVALID_ARG);
  assert_string_equal(err.key, "boost_pressure_pa");
}

/* The rules the first table leaves out: each range's other end, lists and
 * names continued or repeated, maintenance and configuration entries that
 * are not what they should be. */
static void more_bad_inputs_get_their_status_line_and_key_and_change_nothing(void **state) {
  (void)state;
  static char too_long_number[128], too_long_name[512];
  snprintf(too_long_number, sizeof too_long_number, OK_PREFIX "[vessel]\nmass_kg = 1.%070d\n", 1);
  /* two lines of 150 characters, each ending with '+': a 300-character name */
  int n = snprintf(too_long_name, sizeof too_long_name, OK_PREFIX "[configurations]\nallowed = ");
  for (int line = 0; line < 2; line++) {
    for (int i = 0; i < 50; i++) {
      n += snprintf(too_long_name + n, sizeof too_long_name - (size_t)n, "E1+");
    }
    n += snprintf(too_long_name + n, sizeof too_long_name - (size_t)n, "\n  ");
  }
  snprintf(too_long_name + n, sizeof too_long_name - (size_t)n, "M1\n");
  const bad_case_t cases[] = {
      {"negative thrust deduction", OK_PREFIX "[vessel]\nthrust_deduction = -0.1\n",
       RC_E_INVALID_ARG, 4, "vessel", "thrust_deduction"},
      {"negative speed sd fraction", OK_PREFIX "[mission]\nspeed_sd_fraction = -0.5\n",
       RC_E_INVALID_ARG, 4, "mission", "speed_sd_fraction"},
      {"efficiency above 1", OK_PREFIX "efficiency = 1.5\n", RC_E_INVALID_ARG, 3, "electrical",
       "efficiency"},
      {"steps not whole", OK_PREFIX "[engine]\nmin_on_steps = 2.5\n", RC_E_INVALID_ARG, 4,
       "engine", "min_on_steps"},
      {"steps past 64", OK_PREFIX "[motor]\nmin_off_steps = 65\n", RC_E_INVALID_ARG, 4, "motor",
       "min_off_steps"},
      {"negative steps", OK_PREFIX "[system]\nmax_switches = -1\n", RC_E_INVALID_ARG, 4, "system",
       "max_switches"},
      {"number of 72 characters", too_long_number, RC_E_PARSE, 4, "vessel", "mass_kg"},
      {"list line of a comma alone", OK_PREFIX "[mission]\nspeeds_mps = ,\n  4\n", RC_E_PARSE, 4,
       "mission", "speeds_mps"},
      {"list continued by another key",
       OK_PREFIX "[mission]\nspeeds_mps = 4, 5,\nspeed_sd_fraction = 0.1\n", RC_E_PARSE, 5,
       "mission", "speed_sd_fraction"},
      {"maintenance step not a number", OK_PREFIX "[maintenance]\nM2 = x\n", RC_E_PARSE, 4,
       "maintenance", "M2"},
      {"maintenance range end not a number", OK_PREFIX "[maintenance]\nM2 = 2-x\n", RC_E_PARSE,
       4, "maintenance", "M2"},
      {"maintenance given twice", OK_PREFIX "[maintenance]\nM2 = 2\nM2 = 3\n", RC_E_PARSE, 5,
       "maintenance", "M2"},
      {"maintenance without steps", OK_PREFIX "[maintenance]\nM2 =\n", RC_E_PARSE, 4,
       "maintenance", "M2"},
      {"configuration with an invalid unit name", OK_PREFIX "[configurations]\nallowed = E$/M1\n",
       RC_E_INVALID_ARG, 4, "configurations", "allowed"},
      {"configuration with a name longer than a unit's",
       OK_PREFIX "[configurations]\nallowed = E12345678901234567890/M1\n", RC_E_INVALID_ARG, 4,
       "configurations", "allowed"},
      {"allowed given twice", OK_PREFIX "[configurations]\nallowed = E1/M1\nallowed = E2/M2\n",
       RC_E_PARSE, 5, "configurations", "allowed"},
      {"no configuration given", OK_PREFIX "[configurations]\nforbidden =\n", RC_E_INVALID_ARG, 4,
       "configurations", "forbidden"},
      {"configuration name continued past its longest", too_long_name, RC_E_PARSE, 5,
       "configurations", "allowed"},
      {"groups given twice",
       OK_PREFIX "[system]\ngroups = engine, motor\ngroups = engine, motor\n", RC_E_PARSE, 5,
       "system", "groups"},
      {"kind given twice", OK_PREFIX "[engine]\nkind = boost_leak\nkind = boost_leak\n",
       RC_E_PARSE, 5, "engine", "kind"},
      {"units given twice", OK_PREFIX "[engine]\nunits = E1\nunits = E2\n", RC_E_PARSE, 5,
       "engine", "units"},
      {"a unit taken from a group not described again", OK_PREFIX "[engine]\nunits = E1, M1\n",
       RC_E_INVALID_ARG, 4, "engine", "units"},
      {"unknown key of a motor group", OK_PREFIX "[motor]\nbogus = 1\n", RC_E_UNKNOWN_KEY, 4,
       "motor", "bogus"},
  };
  int failures = 0;
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    failures += check_bad(&cases[i], cases[i].text);
  }
  assert_int_equal(failures, 0);
}

/* What the parser accepts around the edges: '-' in names, a last line with
 * no newline, a comment after a tab on a continued line, lists of groups,
 * units and configurations continued on the next line, a kind alone. */
static void lists_names_and_comments_parse_across_lines(void **state) {
  (void)state;
  rc_scenario_t s = parse_ok("[engine]\nunits = E-1, E_2\n");
  assert_string_equal(s.system.unit[0].name, "E-1");
  assert_string_equal(s.system.unit[1].name, "E_2");
  s = parse_ok("[vessel]\nmass_kg = 150000");
  assert_true(s.vessel.mass_kg == 150000.0);
  s = parse_ok("[mission]\nspeeds_mps = 4,\n  5\t; a comment after a tab\n");
  assert_int_equal(s.steps, 2);
  assert_true(s.speed_mps[0] == 4.0 && s.speed_mps[1] == 5.0);
  s = parse_ok("[configurations]\nallowed = E1/M1, E2/\n  M2\n");
  assert_int_equal(s.system.configurations, 2);
  assert_string_equal(config_name(&s.system, 0), "E1/M1");
  assert_string_equal(config_name(&s.system, 1), "E2/M2");
  s = parse_ok("[system]\ngroups = engine,\n  motor\n[engine]\nkind = boost_leak\n"
               "units = E1,\n  E2, E3\n[motor]\nkind = eccentricity\nunits = M1, M2\n");
  assert_int_equal(s.system.groups, 2);
  assert_int_equal(s.system.group[0].units, 3);
  assert_int_equal(s.system.configurations, 21);
  s = parse_ok("[engine]\nkind = boost_leak\n");
  assert_int_equal(s.system.units, 4);
  assert_int_equal(s.system.configurations, 9);
}

/* Every structural rule of rc_scenario_validate, on the reference broken
 * one field at a time in code: the status, and the section and key named. */
static void validate_rejects_malformed_systems_with_the_place_named(void **state) {
  (void)state;
  enum { CASES = 23 };
  for (int c = 0; c < CASES; c++) {
    rc_scenario_t s = reference();
    rc_system_t *sys = &s.system;
    const char *section = "system", *key = "groups";
    switch (c) {
    case 0: sys->groups = 0; break;
    case 1: sys->groups = RC_MAX_GROUPS + 1; break;
    /* a group's own faults: [group] units */
    case 2: snprintf(sys->group[1].name, RC_NAME_MAX, "mo tor"), section = "mo tor"; break;
    case 3: snprintf(sys->group[1].name, RC_NAME_MAX, "vessel"), section = "vessel"; break;
    case 4: sys->group[1].kind = NULL, section = "motor"; break;
    case 5: sys->group[1].units = 0, section = "motor"; break;
    case 6: sys->group[1].units = RC_MAX_GROUP_UNITS + 1, section = "motor"; break;
    case 7: sys->group[1].first_unit = 1, section = "motor"; break;
    case 8: snprintf(sys->group[1].name, RC_NAME_MAX, "engine"); break;
    case 9: sys->units = 5; break;
    /* a unit's: its group's units, or [system] units when it has no group */
    case 10: snprintf(sys->unit[0].name, RC_NAME_MAX, "E 1"), section = "engine"; break;
    case 11: sys->unit[0].group = 7, key = "units"; break;
    case 12: snprintf(sys->unit[1].name, RC_NAME_MAX, "E1"), section = "engine"; break;
    case 13: sys->configurations = 0, section = "configurations", key = ""; break;
    case 14:
      sys->configurations = RC_MAX_CONFIGURATIONS + 1, section = "configurations", key = "";
      break;
    case 15: sys->configuration[3].subset[0] = 0, section = "configurations", key = ""; break;
    case 16: sys->configuration[3].subset[1] = 4, section = "configurations", key = ""; break;
    case 17: s.steps = 0, section = "mission", key = "speeds_mps"; break;
    case 18: s.steps = RC_MAX_STEPS + 1, section = "mission", key = "speeds_mps"; break;
    case 19: s.speed_sd_steps = 3, section = "mission", key = "speeds_sd_mps"; break;
    case 20: BOOST(sys->unit[0]).engine.vibration_points = 0, section = "engine";
      key = "vibration_speed_rpm";
      break;
    case 21: BOOST(sys->unit[1]).engine.vibration_points = RC_MAX_VIBRATION_POINTS + 1;
      section = "engine.E2", key = "vibration_speed_rpm";
      break;
    default: s.sea_factors = 0, section = "mission", key = "sea_state_speed_factors"; break;
    }
    if ((c >= 2 && c <= 7) || c == 10 || c == 12) {
      key = "units";
    }
    if (c == CASES - 1) {
      s.sea_states = 1, s.sea_state_weight[0] = 1.0;
    }
    rc_scenario_error_t err;
    memset(&err, 0, sizeof err);
    if (rc_scenario_validate(&s, &err) != RC_E_INVALID_ARG || strcmp(err.section, section) != 0 ||
        strcmp(err.key, key) != 0) {
      fail_msg("case %d: [%s] %s (%s), expected [%s] %s", c, err.section, err.key, err.message,
               section, key);
    }
    assert_true(err.message[0] != '\0');
  }
}

/* A mission built from no scenario, a dump into no buffer and a dump of a
 * number too large to print in full. */
static void mission_and_dump_take_no_null_and_print_large_numbers(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  rc_mission_t m;
  assert_int_equal(rc_scenario_mission(NULL, &m), RC_E_INVALID_ARG);
  assert_int_equal(rc_scenario_mission(&s, NULL), RC_E_INVALID_ARG);
  const size_t len = rc_scenario_dump(&s, NULL, 0);
  char *text = dump(&s);
  assert_int_equal(len, strlen(text)); /* the length without a buffer is the same */
  free(text);
  s.vessel.mass_kg = 1e10; /* an integer past 10^7: printed as %g, read back exactly */
  text = dump(&s);
  assert_non_null(strstr(text, "mass_kg = 1e+10\n"));
  free(text);
  assert_round_trip(&s);
}

/* --- Chains of named stages, demand missions --- */

/* A valid override that a chain of its own allows (OK_PREFIX's
 * [electrical] does not), and a chain the reference's groups can deliver
 * to that is not the reference's shape. */
#define CHAIN_OK "[system]\nmax_switches = 3\n"
#define THREE "[chain]\nstages = shaft, electrical, fuel\nunits = kW, kW, kg/h\n"

static void chain_and_form_errors_get_their_status_line_and_key_and_change_nothing(void **state) {
  (void)state;
  const bad_case_t cases[] = {
      {"unknown [chain] key", CHAIN_OK "[chain]\nstages = shaft\nsizes = 1\n", RC_E_UNKNOWN_KEY,
       5, "chain", "sizes"},
      {"[chain] stages given twice",
       CHAIN_OK "[chain]\nstages = shaft, electrical\nunits = kW, kW\nstages = shaft\n",
       RC_E_PARSE, 6, "chain", "stages"},
      {"[chain] units given twice",
       CHAIN_OK "[chain]\nunits = kW\nstages = shaft\n[chain]\nunits = kW\n", RC_E_PARSE, 7,
       "chain", "units"},
      {"[chain] empty stages", CHAIN_OK "[chain]\nstages =\n", RC_E_PARSE, 4, "chain", "stages"},
      {"[chain] empty loads", CHAIN_OK THREE "loads =\n", RC_E_PARSE, 6, "chain", "loads"},
      {"[chain] invalid stage name", CHAIN_OK "[chain]\nstages = shaft, elec trical\n",
       RC_E_PARSE, 4, "chain", "stages"},
      {"[chain] stage name too long", CHAIN_OK "[chain]\nstages = s234567890123456\n",
       RC_E_PARSE, 4, "chain", "stages"},
      {"[chain] unit with a space",
       CHAIN_OK "[chain]\nstages = flow, shaft\nunits = m^3 /h, kW\n", RC_E_PARSE, 5, "chain",
       "units"},
      {"[chain] unit with a bracket", CHAIN_OK "[chain]\nstages = flow\nunits = [kW]\n",
       RC_E_PARSE, 5, "chain", "units"},
      {"[chain] unit of 16 characters", CHAIN_OK "[chain]\nstages = flow\nunits = abcdefghijklmnop\n",
       RC_E_PARSE, 5, "chain", "units"},
      {"[chain] stage named twice", CHAIN_OK "[chain]\nstages = shaft, fuel,\n  shaft\n",
       RC_E_INVALID_ARG, 5, "chain", "stages"},
      {"[chain] five stages", CHAIN_OK "[chain]\nstages = a, b, c, d, e\n", RC_E_INVALID_ARG, 4,
       "chain", "stages"},
      {"[chain] five units", CHAIN_OK "[chain]\nunits = kW, kW, kW, kW, kW\n", RC_E_INVALID_ARG, 4,
       "chain", "units"},
      {"[chain] efficiency 0", CHAIN_OK THREE "efficiencies = 1, 0, 0.5\n", RC_E_INVALID_ARG, 6,
       "chain", "efficiencies"},
      {"[chain] efficiency above 1", CHAIN_OK THREE "efficiencies = 1, 1.5, 0.5\n",
       RC_E_INVALID_ARG, 6, "chain", "efficiencies"},
      {"[chain] efficiency not a number", CHAIN_OK THREE "efficiencies = 1, high, 0.5\n",
       RC_E_PARSE, 6, "chain", "efficiencies"},
      {"[chain] NaN efficiency", CHAIN_OK THREE "efficiencies = 1, nan, 0.5\n", RC_E_PARSE, 6,
       "chain", "efficiencies"},
      {"[chain] negative load", CHAIN_OK THREE "loads = 0, -6, 0\n", RC_E_INVALID_ARG, 6, "chain",
       "loads"},
      {"[chain] load above 1e12", CHAIN_OK THREE "loads = 0, 2e12, 0\n", RC_E_INVALID_ARG, 6,
       "chain", "loads"},
      {"[chain] fewer units than stages", CHAIN_OK "[chain]\nstages = shaft, electrical\nunits = kW\n",
       RC_E_INVALID_ARG, 5, "chain", "units"},
      {"[chain] more efficiencies than stages", CHAIN_OK THREE "efficiencies = 1, 0.9, 0.8, 0.7\n",
       RC_E_INVALID_ARG, 6, "chain", "efficiencies"},
      {"[chain] fewer loads than stages", CHAIN_OK THREE "loads = 0, 6\n", RC_E_INVALID_ARG, 6,
       "chain", "loads"},
      {"[chain] without units", CHAIN_OK "[chain]\n\nstages = shaft, electrical\n",
       RC_E_INVALID_ARG, 5, "chain", "units"},
      {"[chain] units without stages", CHAIN_OK "[chain]\nunits = kW, kW\n", RC_E_INVALID_ARG, 4,
       "chain", "units"},
      {"[chain] loads without stages", CHAIN_OK "[chain]\nloads = 0, 6\n", RC_E_INVALID_ARG, 4,
       "chain", "loads"},
      {"[chain] first stage's efficiency not 1", CHAIN_OK THREE "efficiencies = 0.9, 0.9, 0.9\n",
       RC_E_INVALID_ARG, 6, "chain", "efficiencies"},
      /* groups and their stages */
      {"a group's own stage missing from the chain",
       CHAIN_OK "[chain]\nstages = shaft, power\nunits = kW, kW\n", RC_E_INVALID_ARG, 0, "engine",
       "delivers"},
      {"a group delivering a stage the chain does not have",
       CHAIN_OK THREE "[motor]\ndelivers = thrust\n", RC_E_INVALID_ARG, 7, "motor", "delivers"},
      {"a kind delivering a stage of another unit", CHAIN_OK THREE "[engine]\n\ndelivers = fuel\n",
       RC_E_INVALID_ARG, 8, "engine", "delivers"},
      {"a kind whose own stage has another unit",
       CHAIN_OK "[chain]\nstages = shaft, electrical\nunits = kW, MW\n", RC_E_INVALID_ARG, 0,
       "engine", "delivers"},
      {"[electrical] on a chain of its own", CHAIN_OK THREE "[electrical]\nhotel_load_kw = 9\n",
       RC_E_INVALID_ARG, 7, "electrical", "hotel_load_kw"},
      {"[electrical] with a [chain] of the reference's shape",
       CHAIN_OK "[chain]\nstages = shaft, electrical\nunits = kW, kW\nefficiencies = 1, 0.9\n"
                "[electrical]\nefficiency = 0.8\n",
       RC_E_INVALID_ARG, 8, "electrical", "efficiency"},
      /* the two forms' keys */
      {"demands and speeds", CHAIN_OK "[mission]\ndemands = 10, 20\nspeeds_mps = 4, 5\n",
       RC_E_INVALID_ARG, 5, "mission", "speeds_mps"},
      {"demands with a speed sd", CHAIN_OK "[mission]\ndemands = 10, 20\nspeeds_sd_mps = 1\n",
       RC_E_INVALID_ARG, 5, "mission", "speeds_sd_mps"},
      {"demands with a speed sd fraction",
       CHAIN_OK "[mission]\nspeed_sd_fraction = 0.1\ndemands = 10, 20\n", RC_E_INVALID_ARG, 4,
       "mission", "speed_sd_fraction"},
      {"demands with sea-state speed factors",
       CHAIN_OK "[mission]\ndemands = 10, 20\nsea_state_weights = 1\n"
                "sea_state_speed_factors = 1.1\n",
       RC_E_INVALID_ARG, 6, "mission", "sea_state_speed_factors"},
      {"demands with a vessel key", CHAIN_OK "[vessel]\nmass_kg = 1e5\n[mission]\ndemands = 10\n",
       RC_E_INVALID_ARG, 4, "vessel", "mass_kg"},
      {"speeds with a demand sd", CHAIN_OK "[mission]\nspeeds_mps = 4, 5\ndemands_sd = 1\n",
       RC_E_INVALID_ARG, 5, "mission", "demands_sd"},
      {"speeds with a demand sd fraction", CHAIN_OK "[mission]\ndemand_sd_fraction = 0.1\n",
       RC_E_INVALID_ARG, 4, "mission", "demand_sd_fraction"},
      {"speeds with sea-state demand factors",
       CHAIN_OK "[mission]\nsea_state_weights = 1\nsea_state_demand_factors = 1.1\n",
       RC_E_INVALID_ARG, 5, "mission", "sea_state_demand_factors"},
      /* a demand mission's own limits */
      {"a negative demand", CHAIN_OK "[mission]\ndemands = 10, -1\n", RC_E_INVALID_ARG, 4,
       "mission", "demands"},
      {"a demand above 1e9", CHAIN_OK "[mission]\ndemands = 10, 1.5e9\n", RC_E_INVALID_ARG, 4,
       "mission", "demands"},
      {"a demand sd above 1e9", CHAIN_OK "[mission]\ndemands = 10\ndemands_sd = 2e9\n",
       RC_E_INVALID_ARG, 5, "mission", "demands_sd"},
      {"demand sds of another length", CHAIN_OK "[mission]\ndemands = 10, 20, 30\ndemands_sd = 1, 2\n",
       RC_E_INVALID_ARG, 0, "mission", "demands_sd"},
      {"a demand sd and a fraction",
       CHAIN_OK "[mission]\ndemands = 10\ndemands_sd = 1\ndemand_sd_fraction = 0.1\n",
       RC_E_INVALID_ARG, 0, "mission", "demand_sd_fraction"},
      {"sea-state weights without demand factors",
       CHAIN_OK "[mission]\ndemands = 10\nsea_state_weights = 1, 2\n", RC_E_INVALID_ARG, 0,
       "mission", "sea_state_demand_factors"},
      {"a demand factor above 3",
       CHAIN_OK "[mission]\ndemands = 10\nsea_state_weights = 1\nsea_state_demand_factors = 4\n",
       RC_E_INVALID_ARG, 6, "mission", "sea_state_demand_factors"},
  };
  int failures = 0;
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    failures += check_bad(&cases[i], cases[i].text);
  }
  assert_int_equal(failures, 0);
}

/* The messages name what is wrong: the stages a chain has, the two units. */
static void stage_errors_name_the_stages_and_the_units(void **state) {
  (void)state;
  rc_scenario_t s = reference();
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_parse(&s, THREE "[motor]\ndelivers = thrust\n", &err),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(err.message, "\"thrust\""));
  assert_non_null(strstr(err.message, "shaft, electrical, fuel"));
  assert_null(strstr(err.message, "its kind's"));
  assert_int_equal(
      rc_scenario_parse(&s,
                        "[chain]\nstages = drive, fuel\nunits = kW, kW\n[system]\ngroups = motor\n"
                        "[motor]\nkind = eccentricity\nunits = M1\n",
                        &err),
      RC_E_INVALID_ARG);
  assert_string_equal(err.section, "motor");
  assert_non_null(strstr(err.message, "\"shaft\" (its kind's)"));
  assert_non_null(strstr(err.message, "drive, fuel"));
  assert_int_equal(rc_scenario_parse(&s, THREE "[engine]\ndelivers = fuel\n", &err),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(err.message, "boost_leak"));
  assert_non_null(strstr(err.message, "delivers kW"));
  assert_non_null(strstr(err.message, "fuel carries kg/h"));
  assert_int_equal(rc_scenario_parse(&s, "[chain]\nstages = flow\nunits = L/s\n[system]\n"
                                         "groups = pumps\n[pumps]\nkind = centrifugal_pump\n"
                                         "units = P1\n",
                                     &err),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(err.message, "m^3/h"));
  assert_non_null(strstr(err.message, "L/s"));
  /* the stages named in a chain's error report */
  assert_int_equal(rc_scenario_parse(&s, "[chain]\nstages = flow\n", &err), RC_E_INVALID_ARG);
  assert_non_null(strstr(err.message, "units = "));
  assert_int_equal(rc_scenario_parse(&s, "[chain]\nstages = a, b\nunits = kW\n", &err),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(err.message, "1 values for 2 stages"));
  rc_scenario_t ref = reference();
  assert_same_scenario(&s, &ref);
}

/* A chain the text describes: its stages, their units, efficiencies (1
 * unless given) and loads (0 unless given); each group on the stage its
 * kind names or the one it says; the base's stages when no [chain]. */
static void a_chain_is_read_with_its_defaults_and_groups_find_their_stages(void **state) {
  (void)state;
  rc_scenario_t s = parse_ok(THREE "loads = 0.5, 6, 0\n[motor]\ndelivers = shaft\n");
  const rc_system_t *sys = &s.system;
  assert_int_equal(sys->stages, 3);
  assert_string_equal(sys->stage[2].name, "fuel");
  assert_string_equal(sys->stage[2].unit, "kg/h");
  for (size_t k = 0; k < 3; k++) {
    assert_true(sys->stage[k].efficiency == 1.0);
  }
  assert_true(sys->stage[0].load == 0.5 && sys->stage[1].load == 6.0 && sys->stage[2].load == 0.0);
  assert_int_equal(sys->group[0].stage, 1);
  assert_int_equal(sys->group[1].stage, 0);
  rc_mission_t m;
  assert_int_equal(rc_scenario_mission(&s, &m), RC_OK);
  assert_int_equal(m.stages, 3);
  assert_true(m.demand[0].stage[1] == m.demand[0].stage[0] + 6.0);
  assert_round_trip(&s);
  /* the chain kept from the base of a later text */
  rc_scenario_t later = s;
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_parse(&later, "[motor.M2]\neccentricity = 2e-5\n", &err), RC_OK);
  assert_memory_equal(later.system.stage, s.system.stage, sizeof s.system.stage);
  assert_int_equal(later.system.stages, 3);
  /* a group moved to another stage of the same unit, structure kept */
  s = parse_ok("[motor]\ndelivers = electrical\n");
  assert_int_equal(s.system.group[1].stage, 1);
  assert_int_equal(s.system.configurations, 9);
  assert_round_trip(&s);
  /* the reference's shape written as [chain] is the reference */
  s = parse_ok("[chain]\nstages = shaft, electrical\nunits = kW, kW\nefficiencies = 1, 0.85\n"
               "loads = 0, 6\n");
  rc_scenario_t ref = reference();
  assert_same_scenario(&s, &ref);
}

/* A demand mission: its values are stage 0's demands; the form switch
 * leaves none of the base's uncertainty but what the text gives. */
static void a_demand_mission_starts_with_no_uncertainty_but_its_own(void **state) {
  (void)state;
  rc_scenario_t base =
      parse_ok("[mission]\nspeed_sd_fraction = 0.1\nsea_state_weights = 1, 2\n"
               "sea_state_speed_factors = 0.9, 1.1\n");
  assert_true(base.speed_sd_fraction == 0.1 && base.sea_states == 2);
  rc_scenario_t s = base;
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_parse(&s, "[mission]\ndemands = 10, 200, 3000\n", &err), RC_OK);
  assert_int_equal(s.mission_form, RC_MISSION_DEMANDS);
  assert_int_equal(s.steps, 3);
  assert_true(s.speed_sd_fraction == 0.0);
  assert_int_equal(s.sea_states, 0);
  assert_int_equal(s.sea_factors, 0);
  assert_int_equal(s.speed_sd_steps, 1);
  assert_true(s.speed_sd_mps[0] == 0.0);
  rc_mission_t m;
  assert_int_equal(rc_scenario_mission(&s, &m), RC_OK);
  assert_int_equal(m.form, RC_MISSION_DEMANDS);
  assert_false(rc_mission_uncertain(&m, 0));
  assert_true(m.demand[2].stage[0] == 3000.0); /* a demand, not a speed cubed */
  assert_close(m.demand[2].stage[1], 3000.0 / 0.85 + 6.0, 1e-15, 0.0);
  /* what the text gives is kept */
  s = base;
  assert_int_equal(rc_scenario_parse(&s, "[mission]\ndemands = 10, 200\nsea_state_weights = 1\n"
                                         "sea_state_demand_factors = 1.2\n",
                                     &err),
                   RC_OK);
  assert_int_equal(s.sea_states, 1);
  assert_true(s.sea_state_speed_factor[0] == 1.2 && s.speed_sd_fraction == 0.0);
  s = base;
  assert_int_equal(rc_scenario_parse(&s, "[mission]\ndemands = 10, 200\ndemand_sd_fraction = 0.25\n",
                                     &err),
                   RC_OK);
  assert_true(s.speed_sd_fraction == 0.25 && s.sea_states == 0);
  /* back to speeds from a demand mission with its uncertainty */
  rc_scenario_t demands = s;
  assert_int_equal(rc_scenario_parse(&demands, "[mission]\ndemands_sd = 5\n", &err), RC_E_INVALID_ARG);
  assert_int_equal(rc_scenario_parse(&demands, "[mission]\ndemand_sd_fraction = 0\ndemands_sd = 5, 6\n",
                                     &err),
                   RC_OK);
  assert_true(demands.speed_sd_mps[1] == 6.0);
  s = demands;
  assert_int_equal(rc_scenario_parse(&s, "[mission]\nspeeds_mps = 4, 5\n", &err), RC_OK);
  assert_int_equal(s.mission_form, RC_MISSION_SPEEDS);
  assert_true(s.speed_sd_mps[0] == 0.0 && s.speed_sd_mps[1] == 0.0 && s.speed_sd_fraction == 0.0);
  /* a demand mission kept from its base takes its keys, not the speeds' */
  s = demands;
  assert_int_equal(rc_scenario_parse(&s, "[mission]\nspeeds_sd_mps = 1\n", &err),
                   RC_E_INVALID_ARG);
  assert_string_equal(err.key, "speeds_sd_mps");
  assert_int_equal(rc_scenario_parse(&s, "[mission]\ndemands_sd = 1.5\n", &err), RC_OK);
  assert_int_equal(s.mission_form, RC_MISSION_DEMANDS);
  assert_true(s.speed_sd_mps[0] == 1.5);
  /* a demand mission's limits are 0 to 1e9, in stage 0's unit */
  s = parse_ok("[mission]\ndemands = 0, 1e9\ndemands_sd = 1e9\n");
  assert_true(s.speed_mps[1] == RC_MAX_DEMAND && s.speed_sd_mps[0] == RC_MAX_DEMAND);
}

/* A demand mission on a chain of its own with every kind of uncertainty
 * dumps to a text that parses back to it. */
static void a_demand_mission_on_a_chain_of_its_own_round_trips(void **state) {
  (void)state;
  const char *const texts[] = {
      "[chain]\nstages = flow, shaft, electrical\nunits = m^3/h, kW, kW\n"
      "efficiencies = 1, 0.7, 0.93000000000000005\nloads = 1.5, 0, 0.25\n"
      "[mission]\ndemands = 410, 395.5, 450, 520.25, 1e6\n"
      "demands_sd = 10, 0, 12.5, 3, 0.1\n"
      "sea_state_weights = 1, 3\nsea_state_demand_factors = 0.9, 1.1499999999999999\n"
      "[system]\ngroups = pumps, motor\n"
      "[pumps]\nkind = centrifugal_pump\nunits = P1, P2\n"
      "[motor]\nkind = eccentricity\nunits = M1\n",
  };
  for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
    rc_scenario_t s = parse_ok(texts[i]);
    assert_int_equal(s.mission_form, RC_MISSION_DEMANDS);
    assert_int_equal(s.system.stages, 3);
    assert_int_equal(s.steps, 5);
    assert_int_equal(s.sea_states, 2);
    assert_int_equal(s.system.group[0].stage, 0);
    assert_int_equal(s.system.group[1].stage, 1);
    assert_true(s.system.stage[2].efficiency == 0.93000000000000005);
    assert_int_equal(rc_scenario_validate(&s, NULL), RC_OK);
    char *text = dump(&s);
    assert_non_null(strstr(text, "\n[chain]\n"));
    assert_non_null(strstr(text, "\ndemands = "));
    assert_null(strstr(text, "[vessel]"));
    assert_null(strstr(text, "[electrical]"));
    assert_null(strstr(text, "speeds_mps"));
    free(text);
    assert_round_trip(&s);
  }
  rc_scenario_t s = parse_ok("[chain]\nstages = load\nunits = m^3/h\n"
                             "[mission]\ndemands = 4, 5\ndemand_sd_fraction = 0.125\n"
                             "[system]\ngroups = pumps\n[pumps]\nkind = centrifugal_pump\n"
                             "delivers = load\nunits = P1\n");
  assert_true(s.speed_sd_fraction == 0.125);
  assert_round_trip(&s);
}

/* The two example systems with chains of their own: a pumping station
 * (one flow stage) and a rover (shaft fed by electrical at 92%, 0.4 kW). */
static void the_demand_examples_describe_their_chains(void **state) {
  (void)state;
  rc_scenario_t s = parse_file("pumping_station.ini");
  assert_int_equal(s.mission_form, RC_MISSION_DEMANDS);
  assert_int_equal(s.steps, 30);
  assert_true(s.speed_mps[0] == 520.0 && s.speed_mps[29] == 870.0);
  assert_int_equal(s.system.stages, 1);
  assert_string_equal(s.system.stage[0].name, "flow");
  assert_string_equal(s.system.stage[0].unit, "m^3/h");
  assert_int_equal(s.system.groups, 1);
  assert_int_equal(s.system.group[0].units, 3);
  assert_int_equal(s.system.group[0].stage, 0);
  assert_int_equal(s.system.configurations, 7);
  rc_mission_t m;
  assert_int_equal(rc_scenario_mission(&s, &m), RC_OK);
  assert_true(m.demand[25].stage[0] == 960.0);
  assert_round_trip(&s);

  s = parse_file("rover.ini");
  assert_int_equal(s.mission_form, RC_MISSION_DEMANDS);
  assert_int_equal(s.steps, 24);
  assert_int_equal(s.system.stages, 2);
  assert_string_equal(s.system.stage[0].name, "shaft");
  assert_string_equal(s.system.stage[1].name, "electrical");
  assert_true(s.system.stage[1].efficiency == 0.92 && s.system.stage[1].load == 0.4);
  assert_int_equal(s.system.group[0].stage, 1); /* the packs feed the electrical stage */
  assert_int_equal(s.system.group[1].stage, 0); /* the drives the shaft */
  assert_int_equal(s.system.configurations, 7 * 15);
  assert_int_equal(rc_scenario_mission(&s, &m), RC_OK);
  assert_true(m.demand[22].stage[0] == 40.0);
  assert_close(m.demand[22].stage[1], 40.0 / 0.92 + 0.4, 1e-15, 0.0);
  assert_round_trip(&s); /* its chain has the reference's shape: dumped as [electrical] */

  /* That dump reads the same onto a base of another chain (the pumping
   * station's): [electrical] brings the reference chain's shape with it. */
  char *text = dump(&s);
  rc_scenario_t onto = parse_file("pumping_station.ini");
  rc_scenario_error_t err;
  if (rc_scenario_parse(&onto, text, &err) != RC_OK) {
    fail_msg("the rover's dump onto the pumping station: %s", err.message);
  }
  assert_int_equal(onto.system.stages, 2);
  char *again = dump(&onto);
  assert_string_equal(again, text);
  free(again);
  free(text);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(default_scenario_is_the_reference_vessel),
      cmocka_unit_test(default_scenario_mission_has_16_steps_from_its_speeds),
      cmocka_unit_test(dump_of_reference_parses_back_identically),
      cmocka_unit_test(dump_of_modified_scenario_with_40_steps_parses_back_identically),
      cmocka_unit_test(dump_of_longest_mission_parses_back_identically),
      cmocka_unit_test(dump_reports_full_length_and_truncates_safely),
      cmocka_unit_test(every_documented_key_appears_in_the_dump_under_its_section),
      cmocka_unit_test(overriding_one_key_changes_just_that_key),
      cmocka_unit_test(overriding_the_speed_list_sets_the_number_of_steps),
      cmocka_unit_test(speed_standard_deviations_reach_the_mission),
      cmocka_unit_test(sea_states_reach_the_mission),
      cmocka_unit_test(overriding_both_vibration_lists_changes_the_table_length),
      cmocka_unit_test(three_gensets_and_two_motors_give_21_configurations),
      cmocka_unit_test(a_group_section_alone_can_change_its_units),
      cmocka_unit_test(allowed_list_keeps_only_those_configurations_in_list_order),
      cmocka_unit_test(forbidden_list_drops_those_configurations),
      cmocka_unit_test(maintenance_takes_a_unit_out_of_service_on_its_steps),
      cmocka_unit_test(restricted_reference_example_forbids_e2_m1_and_rests_m2),
      cmocka_unit_test(a_mission_no_configuration_can_meet_is_not_an_error),
      cmocka_unit_test(long_configuration_names_are_wrapped_and_read_back),
      cmocka_unit_test(every_bad_input_gets_its_status_line_and_key_and_changes_nothing),
      cmocka_unit_test(old_sections_are_refused_with_where_their_keys_live),
      cmocka_unit_test(validate_rejects_inconsistent_systems_built_in_code),
      cmocka_unit_test(parse_rejects_null_arguments),
      cmocka_unit_test(empty_text_changes_nothing),
      cmocka_unit_test(every_example_in_scenarios_parses),
      cmocka_unit_test(reference_example_is_the_built_in_scenario),
      cmocka_unit_test(the_examples_describe_their_systems),
      cmocka_unit_test(values_that_break_the_models_are_refused_with_the_key),
      cmocka_unit_test(more_bad_inputs_get_their_status_line_and_key_and_change_nothing),
      cmocka_unit_test(lists_names_and_comments_parse_across_lines),
      cmocka_unit_test(validate_rejects_malformed_systems_with_the_place_named),
      cmocka_unit_test(mission_and_dump_take_no_null_and_print_large_numbers),
      cmocka_unit_test(chain_and_form_errors_get_their_status_line_and_key_and_change_nothing),
      cmocka_unit_test(stage_errors_name_the_stages_and_the_units),
      cmocka_unit_test(a_chain_is_read_with_its_defaults_and_groups_find_their_stages),
      cmocka_unit_test(a_demand_mission_starts_with_no_uncertainty_but_its_own),
      cmocka_unit_test(a_demand_mission_on_a_chain_of_its_own_round_trips),
      cmocka_unit_test(the_demand_examples_describe_their_chains),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
