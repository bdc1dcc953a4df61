/* Motor eccentricity (reconf/motor.h), Eq. 17:
 * e' = max(max(alpha P_M, 1) (0.6 + phi) e, e); failed once e >= 10.
 * Every expected value below is worked out by hand from that formula. */
#include "unit.h"

#include <stdlib.h>

#include "reconf/motor.h"
#include "reconf/powerchain.h"
#include "reconf/system.h"

static rc_motor_params_t defaults(void) {
  rc_motor_params_t p;
  rc_motor_params_default(&p);
  return p;
}

static void default_params_are_the_reference_values(void **state) {
  (void)state;
  rc_motor_params_t p = defaults();
  assert_true(p.rated_power_kw == 35.0);
  assert_true(p.failure_eccentricity == 10.0);
  assert_true(p.growth_base == 0.6);
}

static void shared_motor_grows_by_load_times_1_1(void **state) {
  (void)state;
  rc_motor_params_t p = defaults();
  /* 40 kW shared: P_M = 20 kW, alpha 0.1 -> factor 2, (0.6 + 0.5) -> 2.2 e. */
  assert_close(rc_motor_next_eccentricity(&p, 1e-3, 0.1, 20.0, 0.5), 2.2e-3, 1e-14, 0.0);
  /* alpha 0.12, 25 kW -> 3; 3 * 1.1 = 3.3. */
  assert_close(rc_motor_next_eccentricity(&p, 2e-3, 0.12, 25.0, 0.5), 6.6e-3, 1e-14, 0.0);
}

static void motor_alone_grows_by_load_times_1_6(void **state) {
  (void)state;
  rc_motor_params_t p = defaults();
  /* 40 kW alone: alpha 0.1 -> 4; (0.6 + 1) -> 6.4 e. */
  assert_close(rc_motor_next_eccentricity(&p, 2e-3, 0.1, 40.0, 1.0), 1.28e-2, 1e-14, 0.0);
  assert_close(rc_motor_next_eccentricity(&p, 1e-5, 0.1, 30.0, 1.0), 4.8e-5, 1e-14, 0.0);
}

static void motor_that_is_off_keeps_its_eccentricity(void **state) {
  (void)state;
  rc_motor_params_t p = defaults();
  /* phi 0, P 0: max(0, 1) * 0.6 * e = 0.6 e < e, so e stays exactly. */
  const double es[] = {0.0, 1e-5, 2e-3, 0.7, 9.99};
  for (size_t i = 0; i < sizeof es / sizeof es[0]; i++) {
    assert_true(rc_motor_next_eccentricity(&p, es[i], 0.1, 0.0, 0.0) == es[i]);
  }
}

static void load_factor_is_floored_at_one(void **state) {
  (void)state;
  rc_motor_params_t p = defaults();
  /* alpha P = 0.5 < 1: the factor is 1, so e' = (0.6 + phi) e. */
  assert_close(rc_motor_next_eccentricity(&p, 1e-3, 0.1, 5.0, 0.5), 1.1e-3, 1e-14, 0.0);
  assert_close(rc_motor_next_eccentricity(&p, 1e-3, 0.1, 5.0, 1.0), 1.6e-3, 1e-14, 0.0);
  /* alpha 0 never loads the motor. */
  assert_close(rc_motor_next_eccentricity(&p, 1e-3, 0.0, 35.0, 1.0), 1.6e-3, 1e-14, 0.0);
  /* Exactly at the floor: alpha P = 1. */
  assert_close(rc_motor_next_eccentricity(&p, 1e-3, 0.1, 10.0, 1.0), 1.6e-3, 1e-14, 0.0);
  /* Just above: 1.2 * 1.6 = 1.92. */
  assert_close(rc_motor_next_eccentricity(&p, 1e-3, 0.1, 12.0, 1.0), 1.92e-3, 1e-14, 0.0);
}

static void eccentricity_never_decreases(void **state) {
  (void)state;
  rc_motor_params_t p = defaults();
  /* (0.6 + 0.2) * max(0.5, 1) = 0.8 < 1: the outer max keeps e. */
  assert_true(rc_motor_next_eccentricity(&p, 3e-3, 0.1, 5.0, 0.2) == 3e-3);
  /* Scan: the result is never below e. */
  for (double phi = 0.0; phi <= 1.0; phi += 0.125) {
    for (double kw = 0.0; kw <= 40.0; kw += 5.0) {
      assert_true(rc_motor_next_eccentricity(&p, 0.5, 0.1, kw, phi) >= 0.5);
    }
  }
}

static void growth_base_parameter_replaces_0_6(void **state) {
  (void)state;
  rc_motor_params_t p = defaults();
  p.growth_base = 0.8;
  /* 2 * (0.8 + 0.5) = 2.6. */
  assert_close(rc_motor_next_eccentricity(&p, 1e-3, 0.1, 20.0, 0.5), 2.6e-3, 1e-14, 0.0);
}

static void motor_fails_at_eccentricity_ten_and_above(void **state) {
  (void)state;
  rc_motor_params_t p = defaults();
  assert_false(rc_motor_failed(&p, 0.0));
  assert_false(rc_motor_failed(&p, 2e-3));
  assert_false(rc_motor_failed(&p, 9.999999));
  assert_true(rc_motor_failed(&p, 10.0));
  assert_true(rc_motor_failed(&p, 10.000001));
  assert_true(rc_motor_failed(&p, 1e6));
  p.failure_eccentricity = 5.0;
  assert_false(rc_motor_failed(&p, 4.99));
  assert_true(rc_motor_failed(&p, 5.0));
}

static void repeated_steps_reach_failure_after_the_hand_counted_number(void **state) {
  (void)state;
  rc_motor_params_t p = defaults();
  /* Alone at 40 kW with alpha 0.1: x6.4 per step from 1e-5.
   * 1e-5 * 6.4^k >= 10  <=>  k >= log(1e6) / log(6.4) = 7.43..., so k = 8. */
  double e = 1e-5;
  int steps = 0;
  while (!rc_motor_failed(&p, e) && steps < 100) {
    e = rc_motor_next_eccentricity(&p, e, 0.1, 40.0, 1.0);
    steps++;
  }
  assert_int_equal(steps, 8);
  assert_close(e, 1e-5 * pow(6.4, 8), 1e-12, 0.0);
}

/* --- Eq. 17 inside the power chain's transition (reference vessel) --- */

/* Dimensions of the reference vessel: E1, E2, M1, M2. */
enum { L1, L2, E1, E2 };
enum { CP1, CN1, CP2, CN2, ALPHA1, ALPHA2 };

typedef struct {
  void *mem;
  rc_particles_t set;
} owned_set_t;

static void make_set(owned_set_t *o, size_t n) {
  rc_system_t sys;
  rc_system_reference(&sys);
  const size_t bytes = rc_particles_bytes(&sys, n);
  o->mem = malloc(bytes);
  assert_non_null(o->mem);
  assert_int_equal(rc_particles_init(&o->set, &sys, n, o->mem, bytes), RC_OK);
  o->set.count = n;
  for (size_t i = 0; i < n; i++) {
    for (size_t d = 0; d < o->set.state_dim; d++) {
      o->set.state[d][i] = 0.0;
    }
    for (size_t d = 0; d < o->set.param_dim; d++) {
      o->set.param[d][i] = 0.0;
    }
    o->set.weight[i] = 1.0 / (double)n;
  }
}

static void transition_failed_motor_stops_and_other_takes_all_power(void **state) {
  (void)state;
  rc_system_t params;
  rc_system_reference(&params);
  owned_set_t in, out;
  make_set(&in, 3);
  make_set(&out, 3);
  rc_particles_t *s = &in.set;
  for (size_t i = 0; i < 3; i++) {
    s->param[ALPHA1][i] = 0.1;
    s->param[ALPHA2][i] = 0.1;
    s->param[CN1][i] = 1.2e-8;
    s->param[CN2][i] = 1.2e-8;
  }
  /* particle 0: motor 1 failed; 1: motor 2 failed; 2: both healthy */
  s->state[E1][0] = 10.0, s->state[E2][0] = 1e-5;
  s->state[E1][1] = 2e-3, s->state[E2][1] = 12.5;
  s->state[E1][2] = 2e-3, s->state[E2][2] = 1e-5;
  rc_powerchain_t *prop = rc_powerchain_create(&params, 3);
  assert_non_null(prop);
  const rc_demand_t demand = rc_chain_demand(&params, 40.0);
  const size_t m12 = (size_t)rc_system_standard(&params);
  assert_int_equal(rc_powerchain_transition(prop, s, &out.set, m12, &demand), RC_OK);
  const rc_particles_t *o = &out.set;
  /* The failed motor keeps its value; the other delivers all 40 kW:
   * max(0.1 * 40, 1) * (0.6 + 1) = 6.4. */
  assert_true(o->state[E1][0] == 10.0);
  assert_close(o->state[E2][0], 6.4 * 1e-5, 1e-14, 0.0);
  assert_close(o->state[E1][1], 6.4 * 2e-3, 1e-14, 0.0);
  assert_true(o->state[E2][1] == 12.5);
  /* Both healthy: 20 kW each, max(2, 1) * 1.1 = 2.2. */
  assert_close(o->state[E1][2], 2.2 * 2e-3, 1e-14, 0.0);
  assert_close(o->state[E2][2], 2.2 * 1e-5, 1e-14, 0.0);
  rc_powerchain_destroy(prop);
  free(in.mem);
  free(out.mem);
}

static void transition_motor_failing_in_one_step_leaves_the_next_to_the_other(void **state) {
  (void)state;
  rc_system_t params;
  rc_system_reference(&params);
  owned_set_t a, b;
  make_set(&a, 1);
  make_set(&b, 1);
  a.set.param[ALPHA1][0] = 0.1;
  a.set.param[ALPHA2][0] = 0.1;
  a.set.state[E1][0] = 4.0; /* 4 * 2.2 = 8.8, then 8.8 * 2.2 = 19.36: fails in step 2 */
  a.set.state[E2][0] = 1e-3;
  rc_powerchain_t *prop = rc_powerchain_create(&params, 1);
  assert_non_null(prop);
  const rc_demand_t demand = rc_chain_demand(&params, 40.0);
  const size_t m12 = (size_t)rc_system_standard(&params);
  assert_int_equal(rc_powerchain_transition(prop, &a.set, &b.set, m12, &demand), RC_OK);
  assert_close(b.set.state[E1][0], 8.8, 1e-14, 0.0);
  assert_close(b.set.state[E2][0], 2.2e-3, 1e-14, 0.0);
  assert_int_equal(rc_powerchain_transition(prop, &b.set, &a.set, m12, &demand), RC_OK);
  assert_close(a.set.state[E1][0], 19.36, 1e-14, 0.0);
  assert_close(a.set.state[E2][0], 4.84e-3, 1e-14, 0.0);
  /* Motor 1 has failed: from now on motor 2 runs alone at 40 kW (x6.4). */
  assert_int_equal(rc_powerchain_transition(prop, &a.set, &b.set, m12, &demand), RC_OK);
  assert_true(b.set.state[E1][0] == a.set.state[E1][0]);
  assert_close(b.set.state[E2][0], 6.4 * 4.84e-3, 1e-14, 0.0);
  /* The failed motor counts for nothing in the capability check: 35 kW < 40. */
  assert_true(rc_powerchain_is_short(&params, &b.set, 0, m12, &demand));
  rc_powerchain_destroy(prop);
  free(a.mem);
  free(b.mem);
}

static void transition_motor_not_commanded_keeps_its_eccentricity(void **state) {
  (void)state;
  rc_system_t params;
  rc_system_reference(&params);
  owned_set_t in, out;
  make_set(&in, 1);
  make_set(&out, 1);
  in.set.param[ALPHA1][0] = 0.1;
  in.set.param[ALPHA2][0] = 0.1;
  in.set.state[E1][0] = 2e-3;
  in.set.state[E2][0] = 1e-5;
  rc_powerchain_t *prop = rc_powerchain_create(&params, 1);
  assert_non_null(prop);
  const rc_demand_t demand = rc_chain_demand(&params, 30.0);
  int e12_m2 = -1;
  assert_int_equal(rc_system_configuration_parse(&params, "E1+E2/M2", &e12_m2), RC_OK);
  assert_int_equal(rc_powerchain_transition(prop, &in.set, &out.set, (size_t)e12_m2, &demand), RC_OK);
  assert_true(out.set.state[E1][0] == 2e-3);
  assert_close(out.set.state[E2][0], 3.0 * 1.6 * 1e-5, 1e-14, 0.0); /* alone, 30 kW */
  rc_powerchain_destroy(prop);
  free(in.mem);
  free(out.mem);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(default_params_are_the_reference_values),
      cmocka_unit_test(shared_motor_grows_by_load_times_1_1),
      cmocka_unit_test(motor_alone_grows_by_load_times_1_6),
      cmocka_unit_test(motor_that_is_off_keeps_its_eccentricity),
      cmocka_unit_test(load_factor_is_floored_at_one),
      cmocka_unit_test(eccentricity_never_decreases),
      cmocka_unit_test(growth_base_parameter_replaces_0_6),
      cmocka_unit_test(motor_fails_at_eccentricity_ten_and_above),
      cmocka_unit_test(repeated_steps_reach_failure_after_the_hand_counted_number),
      cmocka_unit_test(transition_failed_motor_stops_and_other_takes_all_power),
      cmocka_unit_test(transition_motor_failing_in_one_step_leaves_the_next_to_the_other),
      cmocka_unit_test(transition_motor_not_commanded_keeps_its_eccentricity),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
