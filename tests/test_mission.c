/* Mission (reconf/mission.h): speeds to powers and demands per step, the
 * demands from the system's electrical chain. */
#include "unit.h"

#include <string.h>

#include "reconf/mission.h"
#include "system_fixture.h"

/* The reference page's 16 speeds, m/s. */
static const double page_speeds[16] = {4.4, 5.35, 4.2, 5.55, 4.5, 5.15, 4.2, 5.55,
                                       4.4, 5.45, 4.3, 5.9,  4.2, 6.0,  4.2, 6.1};

/* Independent Eq. 15 with Table 1: J solves c J^2 + 0.364 J - 0.4 = 0 (see
 * test_vessel.c), then n = U (1 - w) / (J D). */
static double page_power_kw(double u) {
  const double rho = 1023.0, d = 1.4, w = 0.1, td = 0.2;
  const double r_per_u2 = 0.5 * 0.0043 * rho * 100.0 + 0.5 * 0.8 * 1.225 * 9.0;
  const double c = r_per_u2 / (2.0 * rho * d * d * (1 - td) * (1 - w) * (1 - w));
  const double j = (-0.364 + sqrt(0.364 * 0.364 + 1.6 * c)) / (2.0 * c);
  const double n = u * (1 - w) / (j * d);
  return 4.0 * UNIT_PI * rho * pow(n, 3) * pow(d, 5) * (0.06 - 0.0545 * j) / 1000.0;
}

typedef struct {
  rc_vessel_params_t vessel;
  rc_system_t sys;
} models_t;

static models_t defaults(void) {
  models_t m;
  rc_vessel_params_default(&m.vessel);
  rc_system_reference(&m.sys);
  return m;
}

static void default_mission_powers_lie_between_19_6_and_60_2_kw(void **state) {
  (void)state;
  models_t m = defaults();
  rc_mission_t mission;
  assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, page_speeds, 16), RC_OK);
  assert_int_equal(mission.steps, 16);
  double lo = INFINITY, hi = -INFINITY;
  for (size_t t = 0; t < 16; t++) {
    const double p = mission.demand[t].stage[0];
    assert_true(mission.speed_mps[t] == page_speeds[t]);
    assert_close(p, page_power_kw(page_speeds[t]), 1e-10, 0.0);
    lo = p < lo ? p : lo;
    hi = p > hi ? p : hi;
  }
  /* "about 19.6 to 60.2 kW": the slowest (4.2) and fastest (6.1) steps. */
  assert_close(lo, 19.6, 0.0, 0.05);
  assert_close(hi, 60.2, 0.0, 0.05);
}

static void demand_follows_the_electrical_chain(void **state) {
  (void)state;
  models_t m = defaults();
  rc_mission_t mission;
  assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, page_speeds, 16), RC_OK);
  for (size_t t = 0; t < 16; t++) {
    const rc_demand_t *d = &mission.demand[t];
    assert_close(d->stage[1], d->stage[0] / 0.85 + 6.0, 1e-14, 0.0);
  }
  /* Other electrical parameters are used, not the defaults. */
  m.sys.stage[1].efficiency = 0.9;
  m.sys.stage[1].load = 12.0;
  assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, page_speeds, 3), RC_OK);
  for (size_t t = 0; t < 3; t++) {
    const rc_demand_t *d = &mission.demand[t];
    assert_close(d->stage[1], page_power_kw(page_speeds[t]) / 0.9 + 12.0, 1e-10, 0.0);
  }
}

/* The demand depends on the electrical chain only: a system of other units
 * with the same chain asks the same of them, bit for bit. */
static void demand_does_not_depend_on_the_units(void **state) {
  (void)state;
  models_t m = defaults();
  rc_mission_t reference, gensets;
  assert_int_equal(rc_mission_build(&reference, &m.vessel, &m.sys, page_speeds, 16), RC_OK);
  rc_system_t sys;
  fixture_three_gensets(&sys);
  assert_int_equal(rc_mission_build(&gensets, &m.vessel, &sys, page_speeds, 16), RC_OK);
  assert_memory_equal(&reference, &gensets, sizeof reference);
  /* The reference's D_t = P / 0.85 + 6, computed in that order. */
  for (size_t t = 0; t < 16; t++) {
    const rc_demand_t *d = &reference.demand[t];
    assert_true(d->stage[1] == d->stage[0] / 0.85 + 6.0);
  }
}

static void zero_speed_step_needs_only_the_hotel_load(void **state) {
  (void)state;
  models_t m = defaults();
  const double speeds[] = {5.0, 0.0, 7.0};
  rc_mission_t mission;
  assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, speeds, 3), RC_OK);
  assert_true(mission.demand[1].stage[0] == 0.0);
  assert_close(mission.demand[1].stage[1], 6.0, 1e-15, 0.0);
  assert_close(mission.demand[0].stage[0], page_power_kw(5.0), 1e-10, 0.0);
  assert_close(mission.demand[2].stage[0], page_power_kw(7.0), 1e-10, 0.0);
}

static void longest_mission_fits_and_one_more_step_is_capacity_error(void **state) {
  (void)state;
  models_t m = defaults();
  double speeds[RC_MAX_STEPS + 1];
  for (size_t t = 0; t <= RC_MAX_STEPS; t++) {
    speeds[t] = 4.0 + 0.03 * (double)t;
  }
  rc_mission_t mission;
  assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, speeds, RC_MAX_STEPS), RC_OK);
  assert_int_equal(mission.steps, RC_MAX_STEPS);
  assert_close(mission.demand[RC_MAX_STEPS - 1].stage[0],
               page_power_kw(speeds[RC_MAX_STEPS - 1]), 1e-10, 0.0);
  rc_mission_t before = mission;
  assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, speeds, RC_MAX_STEPS + 1),
                   RC_E_CAPACITY);
  assert_memory_equal(&mission, &before, sizeof mission);
}

static void bad_input_is_rejected_and_mission_left_unchanged(void **state) {
  (void)state;
  models_t m = defaults();
  rc_mission_t mission;
  assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, page_speeds, 16), RC_OK);
  const rc_mission_t before = mission;
  double speeds[16];
  const double bad_values[] = {-0.5, NAN, INFINITY};
  for (size_t b = 0; b < sizeof bad_values / sizeof bad_values[0]; b++) {
    memcpy(speeds, page_speeds, sizeof speeds);
    speeds[9] = bad_values[b]; /* after several good steps */
    assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, speeds, 16),
                     RC_E_INVALID_ARG);
    assert_memory_equal(&mission, &before, sizeof mission);
  }
  assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, page_speeds, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_build(&mission, NULL, &m.sys, page_speeds, 16), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_build(&mission, &m.vessel, NULL, page_speeds, 16),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, NULL, 16), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_build(NULL, &m.vessel, &m.sys, page_speeds, 16),
                   RC_E_INVALID_ARG);
  assert_memory_equal(&mission, &before, sizeof mission);
  /* A vessel the model cannot solve. */
  m.vessel.kt_intercept = 0.0;
  assert_int_equal(rc_mission_build(&mission, &m.vessel, &m.sys, page_speeds, 16),
                   RC_E_INVALID_ARG);
  assert_memory_equal(&mission, &before, sizeof mission);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(default_mission_powers_lie_between_19_6_and_60_2_kw),
      cmocka_unit_test(demand_follows_the_electrical_chain),
      cmocka_unit_test(demand_does_not_depend_on_the_units),
      cmocka_unit_test(zero_speed_step_needs_only_the_hotel_load),
      cmocka_unit_test(longest_mission_fits_and_one_more_step_is_capacity_error),
      cmocka_unit_test(bad_input_is_rejected_and_mission_left_unchanged),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
