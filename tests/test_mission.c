/* Mission (reconf/mission.h): speeds to powers and demands per step, the
 * demands from the system's electrical chain. */
#include "unit.h"

#include <string.h>

#include "reconf/demand.h"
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

/* --- Demand missions: stage 0's demand given per step, no vessel --- */

/* The reference system with a load on stage 0 (a chain of its own). */
static rc_system_t loaded_reference(double load0) {
  rc_system_t sys;
  rc_system_reference(&sys);
  sys.stage[0].load = load0;
  return sys;
}

/* A three-stage chain: stage 0 fed by 1 fed by 2, unequal efficiencies
 * and loads on every stage. */
static rc_system_t three_stages(void) {
  rc_system_t sys;
  rc_system_reference(&sys);
  sys.stages = 3;
  sys.stage[0] = (rc_stage_t){"flow", "m^3/h", 1.0, 12.5};
  sys.stage[1] = (rc_stage_t){"shaft", "kW", 0.8, 3.0};
  sys.stage[2] = (rc_stage_t){"electrical", "kW", 0.95, 0.75};
  return sys;
}

static void demand_mission_values_are_stage_0s_demand_plus_its_load(void **state) {
  (void)state;
  const rc_system_t sys = loaded_reference(2.5);
  const double demand[5] = {0.0, 17.0, 51.0, 1234.5, 3e5}; /* 51: not a speed */
  rc_mission_t m;
  assert_int_equal(rc_mission_build_demands(&m, &sys, demand, 5), RC_OK);
  assert_int_equal(m.form, RC_MISSION_DEMANDS);
  assert_int_equal(m.steps, 5);
  assert_int_equal(m.stages, 2);
  assert_true(m.value_max == RC_MAX_DEMAND);
  for (size_t t = 0; t < 5; t++) {
    assert_true(m.speed_mps[t] == demand[t]); /* the value kept as given */
    assert_true(m.demand[t].stage[0] == demand[t] + 2.5);
    assert_close(m.demand[t].stage[1], (demand[t] + 2.5) / 0.85 + 6.0, 1e-15, 0.0);
    assert_true(m.speed_sd_mps[t] == 0.0);
    assert_memory_equal(&m.demand_bound[t], &m.demand[t], sizeof m.demand[t]);
    assert_memory_equal(&m.demand_max[t], &m.demand[t], sizeof m.demand[t]);
    assert_false(rc_mission_step_uncertain(&m, t));
  }
  /* The same value on the demand law is linear, on the speed law cubic. */
  const rc_demand_t at = rc_mission_demand_at(&m, 40.0);
  assert_true(at.stage[0] == 42.5);
  rc_vessel_params_t vessel;
  rc_vessel_params_default(&vessel);
  rc_mission_t speeds;
  const double u[1] = {4.0};
  assert_int_equal(rc_mission_build(&speeds, &vessel, &sys, u, 1), RC_OK);
  assert_int_equal(speeds.form, RC_MISSION_SPEEDS);
  assert_true(speeds.value_max == RC_MAX_SPEED_MPS);
  assert_close(rc_mission_demand_at(&speeds, 8.0).stage[0] - 2.5,
               8.0 * (speeds.demand[0].stage[0] - 2.5), 1e-12, 0.0);
}

static void a_three_stage_chain_carries_each_stages_demand(void **state) {
  (void)state;
  const rc_system_t sys = three_stages();
  const double demand[3] = {400.0, 0.0, 975.25};
  rc_mission_t m;
  assert_int_equal(rc_mission_build_demands(&m, &sys, demand, 3), RC_OK);
  assert_int_equal(m.stages, 3);
  for (size_t t = 0; t < 3; t++) {
    /* D_0 = x + 12.5, D_1 = D_0 / 0.8 + 3, D_2 = D_1 / 0.95 + 0.75 */
    const double d0 = demand[t] + 12.5;
    const double d1 = 1.25 * d0 + 3.0;
    const double d2 = d1 / 0.95 + 0.75;
    assert_close(m.demand[t].stage[0], d0, 1e-15, 0.0);
    assert_close(m.demand[t].stage[1], d1, 1e-14, 0.0);
    assert_close(m.demand[t].stage[2], d2, 1e-14, 0.0);
    assert_true(m.demand[t].stage[3] == 0.0); /* no fourth stage */
    const rc_demand_t c = rc_chain_demand(&sys, demand[t]);
    assert_memory_equal(&c, &m.demand[t], sizeof c);
    const rc_demand_t at = rc_mission_demand_at(&m, demand[t]);
    assert_memory_equal(&at, &m.demand[t], sizeof at);
  }
  /* Four stages, each efficiency 1 and load 1: D_k = x + k + 1. */
  rc_system_t four = three_stages();
  four.stages = RC_MAX_STAGES;
  for (size_t k = 0; k < RC_MAX_STAGES; k++) {
    four.stage[k].efficiency = 1.0;
    four.stage[k].load = 1.0;
  }
  assert_int_equal(rc_mission_build_demands(&m, &four, demand, 1), RC_OK);
  for (size_t k = 0; k < RC_MAX_STAGES; k++) {
    assert_true(m.demand[0].stage[k] == 400.0 + (double)k + 1.0);
  }
}

static void demands_outside_0_to_the_largest_are_refused(void **state) {
  (void)state;
  const rc_system_t sys = three_stages();
  double demand[RC_MAX_STEPS + 1];
  for (size_t t = 0; t <= RC_MAX_STEPS; t++) {
    demand[t] = 10.0 * (double)t;
  }
  rc_mission_t m;
  demand[3] = RC_MAX_DEMAND; /* the largest is a demand */
  assert_int_equal(rc_mission_build_demands(&m, &sys, demand, RC_MAX_STEPS), RC_OK);
  assert_true(m.demand[3].stage[0] == RC_MAX_DEMAND + 12.5);
  const rc_mission_t before = m;
  const double bad[] = {-1e-9, RC_MAX_DEMAND * (1.0 + 1e-15), NAN, INFINITY, -INFINITY};
  for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
    demand[3] = bad[b];
    assert_int_equal(rc_mission_build_demands(&m, &sys, demand, 8), RC_E_INVALID_ARG);
    assert_memory_equal(&m, &before, sizeof m);
  }
  demand[3] = 30.0;
  assert_int_equal(rc_mission_build_demands(&m, &sys, demand, RC_MAX_STEPS + 1), RC_E_CAPACITY);
  assert_int_equal(rc_mission_build_demands(&m, &sys, demand, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_build_demands(NULL, &sys, demand, 4), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_build_demands(&m, NULL, demand, 4), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_build_demands(&m, &sys, NULL, 4), RC_E_INVALID_ARG);
  /* A chain no mission can be carried on. */
  rc_system_t broken = sys;
  broken.stages = 0;
  assert_int_equal(rc_mission_build_demands(&m, &broken, demand, 4), RC_E_INVALID_ARG);
  broken.stages = RC_MAX_STAGES + 1;
  assert_int_equal(rc_mission_build_demands(&m, &broken, demand, 4), RC_E_INVALID_ARG);
  broken = sys;
  broken.stage[2].efficiency = 0.0;
  assert_int_equal(rc_mission_build_demands(&m, &broken, demand, 4), RC_E_INVALID_ARG);
  assert_memory_equal(&m, &before, sizeof m);
}

static void build_form_builds_the_form_it_is_given(void **state) {
  (void)state;
  models_t md = defaults();
  rc_mission_t a, b;
  assert_int_equal(rc_mission_build_form(&a, RC_MISSION_SPEEDS, &md.vessel, &md.sys, page_speeds,
                                         16),
                   RC_OK);
  assert_int_equal(rc_mission_build(&b, &md.vessel, &md.sys, page_speeds, 16), RC_OK);
  assert_memory_equal(&a, &b, sizeof a);
  /* demands need no vessel */
  assert_int_equal(rc_mission_build_form(&a, RC_MISSION_DEMANDS, NULL, &md.sys, page_speeds, 16),
                   RC_OK);
  assert_int_equal(rc_mission_build_demands(&b, &md.sys, page_speeds, 16), RC_OK);
  assert_memory_equal(&a, &b, sizeof a);
  assert_int_equal(a.form, RC_MISSION_DEMANDS);
  /* a speed mission needs one */
  assert_int_equal(rc_mission_build_form(&b, RC_MISSION_SPEEDS, NULL, &md.sys, page_speeds, 16),
                   RC_E_INVALID_ARG);
  const rc_mission_t before = a;
  assert_int_equal(rc_mission_build_form(&a, (rc_mission_form_t)2, &md.vessel, &md.sys,
                                         page_speeds, 16),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_build_form(&a, (rc_mission_form_t)-1, &md.vessel, &md.sys,
                                         page_speeds, 16),
                   RC_E_INVALID_ARG);
  assert_memory_equal(&a, &before, sizeof a);
}

/* Uncertain demand on a demand mission: a value's standard deviation and
 * the sea states' factors scale the demand itself (linear), the bound is
 * the demand at f_max (x + 4 sd) clamped to RC_MAX_DEMAND, and the mean
 * mission asks the mean factor times the demand. */
static void uncertainty_scales_a_demand_mission_linearly(void **state) {
  (void)state;
  const rc_system_t sys = three_stages();
  const double demand[3] = {400.0, 600.0, 9.9e8};
  rc_mission_t m;
  assert_int_equal(rc_mission_build_demands(&m, &sys, demand, 3), RC_OK);
  const double sd[3] = {80.0, 0.0, 1e7}; /* 80: above any speed, a demand's */
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, 3), RC_OK);
  assert_true(rc_mission_step_uncertain(&m, 0));
  assert_false(rc_mission_step_uncertain(&m, 1));
  assert_close(m.demand_bound[0].stage[0], 400.0 + 4.0 * 80.0 + 12.5, 1e-15, 0.0);
  assert_close(m.demand_bound[2].stage[0], RC_MAX_DEMAND + 12.5, 1e-15, 0.0); /* clamped */
  const rc_demand_t b0 = rc_chain_demand(&sys, 720.0);
  assert_close(m.demand_bound[0].stage[2], b0.stage[2], 1e-14, 0.0);
  assert_memory_equal(&m.demand_bound[1], &m.demand[1], sizeof m.demand[1]);
  /* a particle's draw is the chain's demand at its drawn value */
  rc_mission_draw(&m, 17, 64);
  double top = 0.0;
  for (size_t i = 0; i < 64; i++) {
    const double x = rc_demand_speed(&m, i, 0);
    assert_true(x >= 80.0 && x <= 720.0); /* within 4 sd of 400 */
    top = fmax(top, x);
    const rc_demand_t d = rc_demand_draw(&m, i, 0);
    assert_close(d.stage[0], x + 12.5, 1e-15, 0.0);
    assert_close(d.stage[1], (x + 12.5) / 0.8 + 3.0, 1e-14, 0.0);
  }
  assert_close(rc_mission_demand_max(&m, 64, 0)->stage[0], top + 12.5, 1e-15, 0.0);
  double too_much[1] = {RC_MAX_DEMAND * 2.0};
  assert_int_equal(rc_mission_set_speed_sd(&m, too_much, 1), RC_E_INVALID_ARG);

  /* Sea states: every demand times its state's factor. */
  const double zero[3] = {0.0, 0.0, 0.0};
  assert_int_equal(rc_mission_set_speed_sd(&m, zero, 3), RC_OK);
  const double weights[2] = {3.0, 1.0}, factors[2] = {0.9, 1.2};
  assert_int_equal(rc_mission_set_sea_states(&m, weights, factors, 2), RC_OK);
  assert_close(m.demand_bound[1].stage[0], 1.2 * 600.0 + 12.5, 1e-15, 0.0);
  assert_close(m.demand_bound[2].stage[0], RC_MAX_DEMAND + 12.5, 1e-15, 0.0);
  rc_mission_draw(&m, 5, 32);
  int seen[2] = {0, 0};
  for (size_t i = 0; i < 32; i++) {
    const size_t k = rc_demand_sea_state(&m, i);
    seen[k]++;
    assert_close(rc_demand_draw(&m, i, 1).stage[0], factors[k] * 600.0 + 12.5, 1e-15, 0.0);
  }
  assert_true(seen[0] > 0 && seen[1] > 0);
  /* The mean mission: the mean factor (3 x 0.9 + 1.2) / 4 = 0.975. */
  rc_mission_t mean;
  rc_mission_mean(&mean, &m);
  assert_int_equal(mean.form, RC_MISSION_DEMANDS);
  assert_int_equal(mean.sea_states, 0);
  assert_close(mean.speed_mps[0], 0.975 * 400.0, 1e-15, 0.0);
  assert_close(mean.demand[0].stage[0], 0.975 * 400.0 + 12.5, 1e-15, 0.0);
  assert_close(mean.demand[1].stage[2], rc_chain_demand(&sys, 0.975 * 600.0).stage[2], 1e-14,
               0.0);
  assert_close(mean.speed_mps[2], 0.975 * 9.9e8, 1e-15, 0.0);
  assert_memory_equal(&mean.demand_bound[0], &mean.demand[0], sizeof mean.demand[0]);
  /* a mean factor that takes a value past the largest demand: clamped */
  const double up[2] = {1.0, 1.0}, high[2] = {1.1, 1.3};
  assert_int_equal(rc_mission_set_sea_states(&m, up, high, 2), RC_OK);
  rc_mission_mean(&mean, &m);
  assert_true(mean.speed_mps[2] == RC_MAX_DEMAND);
  assert_close(mean.demand[2].stage[0], RC_MAX_DEMAND + 12.5, 1e-15, 0.0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(default_mission_powers_lie_between_19_6_and_60_2_kw),
      cmocka_unit_test(demand_follows_the_electrical_chain),
      cmocka_unit_test(demand_does_not_depend_on_the_units),
      cmocka_unit_test(zero_speed_step_needs_only_the_hotel_load),
      cmocka_unit_test(longest_mission_fits_and_one_more_step_is_capacity_error),
      cmocka_unit_test(bad_input_is_rejected_and_mission_left_unchanged),
      cmocka_unit_test(demand_mission_values_are_stage_0s_demand_plus_its_load),
      cmocka_unit_test(a_three_stage_chain_carries_each_stages_demand),
      cmocka_unit_test(demands_outside_0_to_the_largest_are_refused),
      cmocka_unit_test(build_form_builds_the_form_it_is_given),
      cmocka_unit_test(uncertainty_scales_a_demand_mission_linearly),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
