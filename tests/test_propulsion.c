/* Propulsion system (reconf/propulsion.h): the 9 configurations, the
 * electrical chain, capability and risk (Eqs. 3, 9), and the transition
 * over a particle set (Eqs. 7-8). */
#include "unit.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/propulsion.h"

#define ARRAYS (RC_STATE_DIM + RC_PARAM_DIM + 1)
#define STEP_S (3.5 * 3600.0)

typedef struct {
  void *mem;
  rc_particles_t set;
} owned_set_t;

static void make_set(owned_set_t *o, size_t capacity, size_t count) {
  const size_t bytes = rc_particles_bytes(capacity);
  o->mem = malloc(bytes);
  assert_non_null(o->mem);
  assert_int_equal(rc_particles_init(&o->set, capacity, o->mem, bytes), RC_OK);
  o->set.count = count;
  for (size_t i = 0; i < capacity; i++) {
    for (int d = 0; d < RC_STATE_DIM; d++) {
      o->set.state[d][i] = 0.0;
    }
    for (int d = 0; d < RC_PARAM_DIM; d++) {
      o->set.param[d][i] = 0.0;
    }
    o->set.weight[i] = count ? 1.0 / (double)count : 0.0;
  }
}

static double *array_at(const rc_particles_t *s, int a) {
  if (a < RC_STATE_DIM) {
    return s->state[a];
  }
  if (a < RC_STATE_DIM + RC_PARAM_DIM) {
    return s->param[a - RC_STATE_DIM];
  }
  return s->weight;
}

static rc_propulsion_params_t defaults(void) {
  rc_propulsion_params_t p;
  rc_propulsion_params_default(&p);
  return p;
}

/* P_max(A) from the page: 108 (0.25 + 0.75 / (1 + A / 0.002)) kW. */
static double ref_pmax(double a) { return 108.0 * (0.25 + 0.75 / (1.0 + a / 0.002)); }

/* Independent leak ODE right-hand side for the default engine; f_N on the
 * 1000..1800 rpm segment of Table 3 is 0.3 - 0.2 u. */
static double ref_rate(double a, double share_kw, double c_p, double c_n) {
  if (a >= 0.01) {
    return 0.0;
  }
  const double p_amb = 1.01325e5;
  const double g = 1.0 / (1.0 + a / 0.002);
  double u = share_kw / ref_pmax(a);
  u = u < 1.0 ? u : 1.0;
  const double p_int = p_amb + 1.0e5 * u * g;
  return c_p * (p_int * p_int - p_amb * p_amb) / p_amb + c_n * (0.3 - 0.2 * u);
}

static double ref_leak(double a, double share_kw, double c_p, double c_n) {
  const long steps = 200000;
  const double h = STEP_S / (double)steps;
  for (long i = 0; i < steps; i++) {
    double k1 = ref_rate(a, share_kw, c_p, c_n);
    double k2 = ref_rate(a + 0.5 * h * k1, share_kw, c_p, c_n);
    double k3 = ref_rate(a + 0.5 * h * k2, share_kw, c_p, c_n);
    double k4 = ref_rate(a + h * k3, share_kw, c_p, c_n);
    a += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    a = a < 0.01 ? a : 0.01;
  }
  return a;
}

/* --- Configurations --- */

static void configuration_index_round_trips_over_all_nine(void **state) {
  (void)state;
  int seen[RC_CONFIGURATIONS] = {0};
  for (int i = 0; i < RC_CONFIGURATIONS; i++) {
    rc_configuration_t c = rc_configuration_at(i);
    assert_in_range(c.engines, 1, 3);
    assert_in_range(c.motors, 1, 3);
    assert_int_equal(rc_configuration_index(c), i);
    seen[(c.engines - 1) * 3 + (c.motors - 1)]++;
    /* engines-major: the engine set changes every three indices */
    assert_int_equal(c.engines, rc_configuration_at(i - i % 3).engines);
  }
  for (int i = 0; i < RC_CONFIGURATIONS; i++) {
    assert_int_equal(seen[i], 1);
  }
}

static void standard_configuration_is_e12_m12_at_index_8(void **state) {
  (void)state;
  rc_configuration_t s = rc_configuration_standard();
  assert_int_equal(s.engines, RC_UNITS_BOTH);
  assert_int_equal(s.motors, RC_UNITS_BOTH);
  assert_int_equal(rc_configuration_index(s), 8);
  rc_configuration_t c = rc_configuration_at(8);
  assert_int_equal(c.engines, RC_UNITS_BOTH);
  assert_int_equal(c.motors, RC_UNITS_BOTH);
}

static void invalid_configuration_has_index_minus_one(void **state) {
  (void)state;
  const rc_configuration_t bad[] = {{0, 1}, {1, 0}, {4, 1}, {1, 4}, {0, 0}, {7, 3}};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    assert_int_equal(rc_configuration_index(bad[i]), -1);
  }
}

static void unit_names_are_e1_e2_e12_and_m1_m2_m12(void **state) {
  (void)state;
  assert_string_equal(rc_engines_name(RC_UNIT1), "E1");
  assert_string_equal(rc_engines_name(RC_UNIT2), "E2");
  assert_string_equal(rc_engines_name(RC_UNITS_BOTH), "E12");
  assert_string_equal(rc_motors_name(RC_UNIT1), "M1");
  assert_string_equal(rc_motors_name(RC_UNIT2), "M2");
  assert_string_equal(rc_motors_name(RC_UNITS_BOTH), "M12");
  assert_string_equal(rc_engines_name(0), "?");
  assert_string_equal(rc_engines_name(4), "?");
  assert_string_equal(rc_motors_name(0), "?");
  assert_string_equal(rc_motors_name(99), "?");
}

static void configuration_parse_accepts_the_documented_forms(void **state) {
  (void)state;
  rc_configuration_t c;
  assert_int_equal(rc_configuration_parse("E12,M2", &c), RC_OK);
  assert_int_equal(c.engines, RC_UNITS_BOTH);
  assert_int_equal(c.motors, RC_UNIT2);
  assert_int_equal(rc_configuration_parse("(E1, M12)", &c), RC_OK);
  assert_int_equal(c.engines, RC_UNIT1);
  assert_int_equal(c.motors, RC_UNITS_BOTH);
  assert_int_equal(rc_configuration_parse("  ( E2 ,M1 )  ", &c), RC_OK);
  assert_int_equal(c.engines, RC_UNIT2);
  assert_int_equal(c.motors, RC_UNIT1);
  /* Every configuration's own names read back to it. */
  for (int i = 0; i < RC_CONFIGURATIONS; i++) {
    rc_configuration_t want = rc_configuration_at(i);
    char text[32];
    snprintf(text, sizeof text, "(%s, %s)", rc_engines_name(want.engines),
             rc_motors_name(want.motors));
    assert_int_equal(rc_configuration_parse(text, &c), RC_OK);
    assert_int_equal(rc_configuration_index(c), i);
  }
}

static void configuration_parse_rejects_garbage_and_leaves_output(void **state) {
  (void)state;
  const char *bad[] = {"",        "garbage", "E12",      "E12,",     ",M2",      "E3,M1",
                       "E1,M3",   "M1,E1",   "E12M2",    "E1,M1,",   "(E1,M1",   "E1,M1)",
                       "E1,M12x", "E,M1",    "E12,M2 x", "((E1,M1))", "E21,M1",  "E1;M1"};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    rc_configuration_t c = {.engines = 77, .motors = 88};
    if (rc_configuration_parse(bad[i], &c) != RC_E_PARSE) {
      fail_msg("\"%s\" was not rejected", bad[i]);
    }
    assert_int_equal(c.engines, 77);
    assert_int_equal(c.motors, 88);
  }
  rc_configuration_t c;
  assert_int_equal(rc_configuration_parse(NULL, &c), RC_E_INVALID_ARG);
  assert_int_equal(rc_configuration_parse("E1,M1", NULL), RC_E_INVALID_ARG);
}

/* --- Electrical chain --- */

static void demand_is_power_over_efficiency_plus_hotel_load(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  assert_true(p.electrical.efficiency == 0.85);
  assert_true(p.electrical.hotel_load_kw == 6.0);
  const double powers[] = {0.0, 19.6, 33.1, 60.2, 91.0};
  for (size_t i = 0; i < sizeof powers / sizeof powers[0]; i++) {
    rc_demand_t d = rc_propulsion_demand(&p, powers[i]);
    assert_true(d.motor_power_kw == powers[i]);
    assert_close(d.engine_demand_kw, powers[i] / 0.85 + 6.0, 1e-15, 0.0);
  }
  p.electrical.efficiency = 0.5;
  p.electrical.hotel_load_kw = 10.0;
  assert_close(rc_propulsion_demand(&p, 20.0).engine_demand_kw, 50.0, 1e-15, 0.0);
}

/* --- Capability and risk --- */

static void engine_shortfall_with_one_engine_degraded(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  owned_set_t o;
  make_set(&o, 1, 1);
  o.set.state[RC_L1][0] = 0.0;   /* P_max 108 kW */
  o.set.state[RC_L2][0] = 0.006; /* g = 0.25: P_max = 108 (0.25 + 0.1875) = 47.25 kW */
  assert_close(ref_pmax(0.006), 47.25, 1e-14, 0.0);
  o.set.state[RC_E1][0] = 1e-3;
  o.set.state[RC_E2][0] = 1e-3;
  const rc_configuration_t e1 = {RC_UNIT1, RC_UNITS_BOTH}, e2 = {RC_UNIT2, RC_UNITS_BOTH},
                           e12 = rc_configuration_standard();
  /* D = 50 kW: engine 2 alone is short, engine 1 alone and both are not. */
  rc_demand_t d = {.motor_power_kw = 30.0, .engine_demand_kw = 50.0};
  assert_false(rc_propulsion_is_short(&p, &o.set, 0, e1, &d));
  assert_true(rc_propulsion_is_short(&p, &o.set, 0, e2, &d));
  assert_false(rc_propulsion_is_short(&p, &o.set, 0, e12, &d));
  /* D = 120 kW: only the pair (155.25 kW) copes. */
  d.engine_demand_kw = 120.0;
  assert_true(rc_propulsion_is_short(&p, &o.set, 0, e1, &d));
  assert_true(rc_propulsion_is_short(&p, &o.set, 0, e2, &d));
  assert_false(rc_propulsion_is_short(&p, &o.set, 0, e12, &d));
  /* Just above and exactly at the pair's sum: short only when above. */
  d.engine_demand_kw = 155.25 + 1e-9;
  assert_true(rc_propulsion_is_short(&p, &o.set, 0, e12, &d));
  d.engine_demand_kw = 155.25;
  assert_false(rc_propulsion_is_short(&p, &o.set, 0, e12, &d));
  free(o.mem);
}

static void motor_shortfall_with_one_failed_motor(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  owned_set_t o;
  make_set(&o, 1, 1);
  o.set.state[RC_E1][0] = 10.0; /* failed */
  o.set.state[RC_E2][0] = 1e-5;
  const rc_configuration_t m1 = {RC_UNITS_BOTH, RC_UNIT1}, m2 = {RC_UNITS_BOTH, RC_UNIT2},
                           m12 = rc_configuration_standard();
  /* 40 kW needs both 35 kW motors; one has failed. */
  rc_demand_t d = rc_propulsion_demand(&p, 40.0);
  assert_true(rc_propulsion_is_short(&p, &o.set, 0, m12, &d));
  assert_true(rc_propulsion_is_short(&p, &o.set, 0, m2, &d));
  /* 30 kW: motor 2 alone suffices; motor 1 alone delivers nothing. */
  d = rc_propulsion_demand(&p, 30.0);
  assert_false(rc_propulsion_is_short(&p, &o.set, 0, m12, &d));
  assert_false(rc_propulsion_is_short(&p, &o.set, 0, m2, &d));
  assert_true(rc_propulsion_is_short(&p, &o.set, 0, m1, &d));
  /* Healthy again: 40 kW with both is fine, with one is short. */
  o.set.state[RC_E1][0] = 9.99;
  d = rc_propulsion_demand(&p, 40.0);
  assert_false(rc_propulsion_is_short(&p, &o.set, 0, m12, &d));
  assert_true(rc_propulsion_is_short(&p, &o.set, 0, m1, &d));
  free(o.mem);
}

/* The engine half of the check can be skipped exactly when the commanded
 * engines meet D_t at A_L,max: P_max(0.01) = 108 (0.25 + 0.75 / 6) = 40.5 kW. */
static void engines_always_meet_exactly_up_to_their_worst_power(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  assert_close(ref_pmax(0.01), 40.5, 1e-14, 0.0);
  rc_demand_t d = {.motor_power_kw = 0.0, .engine_demand_kw = 40.5};
  assert_true(rc_propulsion_engines_always_meet(&p, RC_UNIT1, &d));
  assert_true(rc_propulsion_engines_always_meet(&p, RC_UNIT2, &d));
  d.engine_demand_kw = 40.5 + 1e-9;
  assert_false(rc_propulsion_engines_always_meet(&p, RC_UNIT1, &d));
  assert_true(rc_propulsion_engines_always_meet(&p, RC_UNITS_BOTH, &d));
  d.engine_demand_kw = 81.0 + 1e-9;
  assert_false(rc_propulsion_engines_always_meet(&p, RC_UNITS_BOTH, &d));
  /* Where it holds, no leak up to A_L,max makes the engines short. */
  owned_set_t o;
  make_set(&o, 1, 1);
  d.engine_demand_kw = 81.0;
  o.set.state[RC_L1][0] = o.set.state[RC_L2][0] = 0.01;
  assert_false(rc_propulsion_is_short(&p, &o.set, 0, rc_configuration_standard(), &d));
  free(o.mem);
}

/* rc_propulsion_motors_short is the motor half of rc_propulsion_is_short:
 * with engines that cannot be short, the two agree on every configuration. */
static void motors_short_is_the_motor_half_of_is_short(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  owned_set_t o;
  make_set(&o, 3, 3);
  const double e1[] = {10.0, 1e-3, 12.0}, e2[] = {1e-3, 10.5, 11.0};
  for (size_t i = 0; i < 3; i++) {
    o.set.state[RC_E1][i] = e1[i];
    o.set.state[RC_E2][i] = e2[i];
  }
  for (double need = 0.0; need <= 70.0; need += 5.0) {
    rc_demand_t d = {.motor_power_kw = need, .engine_demand_kw = 0.0};
    for (int a = 0; a < RC_CONFIGURATIONS; a++) {
      rc_configuration_t cfg = rc_configuration_at(a);
      for (size_t i = 0; i < 3; i++) {
        assert_int_equal(rc_propulsion_motors_short(&p, &o.set, i, cfg.motors, &d),
                         rc_propulsion_is_short(&p, &o.set, i, cfg, &d));
      }
    }
  }
  /* Particle 2 has lost both motors: short for any positive demand. */
  rc_demand_t d = {.motor_power_kw = 1.0, .engine_demand_kw = 0.0};
  assert_true(rc_propulsion_motors_short(&p, &o.set, 2, RC_UNITS_BOTH, &d));
  assert_false(rc_propulsion_motors_short(&p, &o.set, 0, RC_UNIT2, &d));
  free(o.mem);
}

static void risk_is_the_weighted_fraction_of_short_particles(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  owned_set_t o;
  make_set(&o, 4, 4);
  const double w[] = {0.1, 0.2, 0.3, 0.4};
  for (size_t i = 0; i < 4; i++) {
    o.set.weight[i] = w[i];
    o.set.state[RC_E1][i] = 1e-3;
    o.set.state[RC_E2][i] = 1e-3;
  }
  /* Particle 1: engine 2 worn out (P_max 40.5); particle 3: motor 1 failed. */
  o.set.state[RC_L2][1] = 0.01;
  o.set.state[RC_E1][3] = 11.0;
  const rc_configuration_t std_cfg = rc_configuration_standard();
  rc_demand_t d = rc_propulsion_demand(&p, 40.0); /* D = 53.06 kW */
  /* Standard configuration: only particle 3 (motors 35 < 40) is short. */
  assert_close(rc_propulsion_risk(&p, &o.set, std_cfg, &d), 0.4, 1e-15, 0.0);
  /* Engine 2 alone: particle 1 (40.5 < 53.06) and particle 3 (motors). */
  const rc_configuration_t e2 = {RC_UNIT2, RC_UNITS_BOTH};
  assert_close(rc_propulsion_risk(&p, &o.set, e2, &d), 0.2 + 0.4, 1e-15, 0.0);
  /* A light step: 30 kW; motor 2 alone copes, so only engine 2 matters. */
  d = rc_propulsion_demand(&p, 30.0); /* D = 41.29 kW > 40.5 */
  assert_close(rc_propulsion_risk(&p, &o.set, e2, &d), 0.2, 1e-15, 0.0);
  /* Motor 1 alone: particle 3 has nothing left. */
  const rc_configuration_t m1 = {RC_UNITS_BOTH, RC_UNIT1};
  assert_close(rc_propulsion_risk(&p, &o.set, m1, &d), 0.4, 1e-15, 0.0);
  free(o.mem);
}

static void risk_is_zero_when_every_particle_copes(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  owned_set_t o;
  make_set(&o, 3, 3);
  for (size_t i = 0; i < 3; i++) {
    o.set.state[RC_L1][i] = 0.001 * (double)i;
    o.set.state[RC_L2][i] = 0.002 * (double)i;
    o.set.state[RC_E1][i] = 2e-3;
    o.set.state[RC_E2][i] = 1e-5;
    assert_false(rc_propulsion_is_short(&p, &o.set, i, rc_configuration_standard(),
                                        &(rc_demand_t){.motor_power_kw = 60.2,
                                                       .engine_demand_kw = 76.8}));
  }
  rc_demand_t d = rc_propulsion_demand(&p, 60.2);
  assert_close(rc_propulsion_risk(&p, &o.set, rc_configuration_standard(), &d), 0.0, 0.0, 0.0);
  /* Every particle short: risk 1. */
  d = rc_propulsion_demand(&p, 71.0); /* more than two motors' 70 kW */
  assert_close(rc_propulsion_risk(&p, &o.set, rc_configuration_standard(), &d), 1.0, 1e-15, 0.0);
  /* An empty set carries no risk. */
  o.set.count = 0;
  assert_true(rc_propulsion_risk(&p, &o.set, rc_configuration_standard(), &d) == 0.0);
  free(o.mem);
}

/* --- Transition --- */

/* A set of n particles with different parameters and states. */
static void varied_set(owned_set_t *o, size_t n) {
  make_set(o, n, n);
  for (size_t i = 0; i < n; i++) {
    const double x = (double)i / (double)n;
    o->set.state[RC_L1][i] = 0.004 * x;
    o->set.state[RC_L2][i] = 0.003 * (1 - x);
    o->set.state[RC_E1][i] = 2e-3 * (1 + x);
    o->set.state[RC_E2][i] = 1e-5 * (1 + 2 * x);
    o->set.param[RC_CP1][i] = 1.4e-12 * (0.8 + 0.4 * x);
    o->set.param[RC_CN1][i] = 1.2e-8 * (1.2 - 0.4 * x);
    o->set.param[RC_CP2][i] = 1.4e-12 * (1.1 - 0.2 * x);
    o->set.param[RC_CN2][i] = 1.2e-8 * (0.9 + 0.2 * x);
    o->set.param[RC_ALPHA1][i] = 0.1 + 0.003 * x;
    o->set.param[RC_ALPHA2][i] = 0.1 - 0.003 * x;
    o->set.weight[i] = (1.0 + x) / (1.5 * (double)n); /* non-uniform */
  }
}

static void transition_copies_parameters_and_weights_unchanged(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  owned_set_t in, out;
  varied_set(&in, 6);
  make_set(&out, 8, 0);
  rc_propulsion_t *prop = rc_propulsion_create(&p, 6);
  assert_non_null(prop);
  assert_int_equal(rc_propulsion_particle_count(prop), 6);
  assert_true(rc_propulsion_params(prop)->electrical.efficiency == 0.85);
  const rc_demand_t d = rc_propulsion_demand(&p, 40.0);
  for (int c = 0; c < RC_CONFIGURATIONS; c++) {
    assert_int_equal(rc_propulsion_transition(prop, &in.set, &out.set, rc_configuration_at(c), &d),
                     RC_OK);
    assert_int_equal(out.set.count, 6);
    for (int k = 0; k < RC_PARAM_DIM; k++) { /* Eq. 8 */
      assert_memory_equal(out.set.param[k], in.set.param[k], 6 * sizeof(double));
    }
    assert_memory_equal(out.set.weight, in.set.weight, 6 * sizeof(double));
    for (size_t i = 0; i < 6; i++) { /* degradation never heals */
      for (int k = 0; k < RC_STATE_DIM; k++) {
        assert_true(out.set.state[k][i] >= in.set.state[k][i]);
      }
    }
  }
  rc_propulsion_destroy(prop);
  free(in.mem);
  free(out.mem);
}

static void transition_integrates_running_engines_with_their_share_of_demand(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  owned_set_t in, out;
  varied_set(&in, 3);
  make_set(&out, 3, 0);
  rc_propulsion_t *prop = rc_propulsion_create(&p, 3);
  assert_non_null(prop);
  const rc_demand_t d = rc_propulsion_demand(&p, 50.0); /* D = 64.82 kW */
  /* Both engines: each carries D / 2. */
  assert_int_equal(
      rc_propulsion_transition(prop, &in.set, &out.set, rc_configuration_standard(), &d), RC_OK);
  for (size_t i = 0; i < 3; i++) {
    const double r1 = ref_leak(in.set.state[RC_L1][i], d.engine_demand_kw / 2,
                               in.set.param[RC_CP1][i], in.set.param[RC_CN1][i]);
    const double r2 = ref_leak(in.set.state[RC_L2][i], d.engine_demand_kw / 2,
                               in.set.param[RC_CP2][i], in.set.param[RC_CN2][i]);
    assert_close(out.set.state[RC_L1][i], r1, 0.0, 1e-5 * (r1 - in.set.state[RC_L1][i]) + 1e-10);
    assert_close(out.set.state[RC_L2][i], r2, 0.0, 1e-5 * (r2 - in.set.state[RC_L2][i]) + 1e-10);
  }
  /* Engine 1 alone carries all of D. */
  const rc_configuration_t e1 = {RC_UNIT1, RC_UNITS_BOTH};
  assert_int_equal(rc_propulsion_transition(prop, &in.set, &out.set, e1, &d), RC_OK);
  for (size_t i = 0; i < 3; i++) {
    const double r1 = ref_leak(in.set.state[RC_L1][i], d.engine_demand_kw,
                               in.set.param[RC_CP1][i], in.set.param[RC_CN1][i]);
    assert_close(out.set.state[RC_L1][i], r1, 0.0, 1e-5 * (r1 - in.set.state[RC_L1][i]) + 1e-10);
  }
  rc_propulsion_destroy(prop);
  free(in.mem);
  free(out.mem);
}

static void transition_with_fine_rk4_agrees_with_cvode(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  owned_set_t in, by_cvode, by_rk4;
  varied_set(&in, 4);
  make_set(&by_cvode, 4, 0);
  make_set(&by_rk4, 4, 0);
  rc_propulsion_t *prop = rc_propulsion_create(&p, 4);
  assert_non_null(prop);
  const rc_demand_t d = rc_propulsion_demand(&p, 50.0);
  const rc_configuration_t e1 = {RC_UNIT1, RC_UNITS_BOTH};
  assert_int_equal(rc_propulsion_transition(prop, &in.set, &by_cvode.set, e1, &d), RC_OK);
  assert_int_equal(rc_propulsion_set_integrator(prop, RC_INTEGRATOR_RK4, 1024), RC_OK);
  assert_int_equal(rc_propulsion_transition(prop, &in.set, &by_rk4.set, e1, &d), RC_OK);
  for (size_t i = 0; i < 4; i++) {
    const double growth = by_cvode.set.state[RC_L1][i] - in.set.state[RC_L1][i];
    assert_true(growth > 0.0);
    assert_close(by_rk4.set.state[RC_L1][i], by_cvode.set.state[RC_L1][i], 0.0,
                 1e-5 * growth + 1e-10);
    /* Engine 2 is off and the motors do not depend on the integrator. */
    assert_true(by_rk4.set.state[RC_L2][i] == in.set.state[RC_L2][i]);
    assert_true(by_rk4.set.state[RC_E1][i] == by_cvode.set.state[RC_E1][i]);
    assert_true(by_rk4.set.state[RC_E2][i] == by_cvode.set.state[RC_E2][i]);
  }
  assert_int_equal(rc_propulsion_set_integrator(prop, RC_INTEGRATOR_RK4, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_propulsion_set_integrator(NULL, RC_INTEGRATOR_CVODE, 8), RC_E_INVALID_ARG);
  rc_propulsion_destroy(prop);
  free(in.mem);
  free(by_cvode.mem);
  free(by_rk4.mem);
}

static void transition_leaves_an_off_engine_leak_unchanged(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  owned_set_t in, out;
  varied_set(&in, 5);
  make_set(&out, 5, 0);
  for (size_t i = 0; i < 5; i++) {
    in.set.param[RC_CP2][i] = 1e-10; /* would grow fast if it ran */
    in.set.param[RC_CP1][i] = 1e-10;
  }
  rc_propulsion_t *prop = rc_propulsion_create(&p, 5);
  assert_non_null(prop);
  const rc_demand_t d = rc_propulsion_demand(&p, 40.0);
  const rc_configuration_t e1 = {RC_UNIT1, RC_UNITS_BOTH}, e2 = {RC_UNIT2, RC_UNIT1};
  assert_int_equal(rc_propulsion_transition(prop, &in.set, &out.set, e1, &d), RC_OK);
  assert_memory_equal(out.set.state[RC_L2], in.set.state[RC_L2], 5 * sizeof(double));
  for (size_t i = 0; i < 5; i++) {
    assert_true(out.set.state[RC_L1][i] > in.set.state[RC_L1][i]);
  }
  assert_int_equal(rc_propulsion_transition(prop, &in.set, &out.set, e2, &d), RC_OK);
  assert_memory_equal(out.set.state[RC_L1], in.set.state[RC_L1], 5 * sizeof(double));
  for (size_t i = 0; i < 5; i++) {
    assert_true(out.set.state[RC_L2][i] > in.set.state[RC_L2][i]);
  }
  rc_propulsion_destroy(prop);
  free(in.mem);
  free(out.mem);
}

static void transition_in_place_equals_out_of_place(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  rc_propulsion_t *prop = rc_propulsion_create(&p, 7);
  assert_non_null(prop);
  const rc_demand_t d = rc_propulsion_demand(&p, 45.0);
  for (int c = 0; c < RC_CONFIGURATIONS; c++) {
    owned_set_t a, out;
    varied_set(&a, 7);
    make_set(&out, 7, 0);
    const rc_configuration_t cfg = rc_configuration_at(c);
    assert_int_equal(rc_propulsion_transition(prop, &a.set, &out.set, cfg, &d), RC_OK);
    assert_int_equal(rc_propulsion_transition(prop, &a.set, &a.set, cfg, &d), RC_OK);
    assert_int_equal(a.set.count, out.set.count);
    for (int k = 0; k < ARRAYS; k++) {
      assert_memory_equal(array_at(&a.set, k), array_at(&out.set, k), 7 * sizeof(double));
    }
    free(a.mem);
    free(out.mem);
  }
  rc_propulsion_destroy(prop);
}

static void transition_rejects_wrong_particle_count(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  rc_propulsion_t *prop = rc_propulsion_create(&p, 4);
  assert_non_null(prop);
  const rc_demand_t d = rc_propulsion_demand(&p, 40.0);
  owned_set_t three, four, small_out, out;
  varied_set(&three, 3);
  varied_set(&four, 4);
  make_set(&small_out, 3, 0);
  make_set(&out, 10, 0);
  const rc_configuration_t s = rc_configuration_standard();
  assert_int_equal(rc_propulsion_transition(prop, &three.set, &out.set, s, &d),
                   RC_E_SIZE_MISMATCH);
  assert_int_equal(out.set.count, 0);
  assert_int_equal(rc_propulsion_transition(prop, &four.set, &small_out.set, s, &d),
                   RC_E_SIZE_MISMATCH);
  assert_int_equal(small_out.set.count, 0);
  /* A larger set trimmed to the right count, into a larger output, works. */
  owned_set_t big;
  varied_set(&big, 6);
  big.set.count = 4;
  assert_int_equal(rc_propulsion_transition(prop, &big.set, &out.set, s, &d), RC_OK);
  assert_int_equal(out.set.count, 4);
  rc_propulsion_destroy(prop);
  free(three.mem);
  free(four.mem);
  free(small_out.mem);
  free(out.mem);
  free(big.mem);
}

static void transition_rejects_invalid_configuration_and_demand(void **state) {
  (void)state;
  rc_propulsion_params_t p = defaults();
  rc_propulsion_t *prop = rc_propulsion_create(&p, 2);
  assert_non_null(prop);
  owned_set_t in, out;
  varied_set(&in, 2);
  make_set(&out, 2, 0);
  const rc_demand_t ok = rc_propulsion_demand(&p, 40.0);
  const rc_configuration_t bad_cfg = {0, RC_UNIT1};
  assert_int_equal(rc_propulsion_transition(prop, &in.set, &out.set, bad_cfg, &ok),
                   RC_E_INVALID_ARG);
  const rc_demand_t bad[] = {{-1.0, 10.0}, {10.0, -1.0}, {NAN, 10.0}, {10.0, INFINITY}};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    assert_int_equal(
        rc_propulsion_transition(prop, &in.set, &out.set, rc_configuration_standard(), &bad[i]),
        RC_E_INVALID_ARG);
  }
  assert_int_equal(
      rc_propulsion_transition(prop, &in.set, &out.set, rc_configuration_standard(), NULL),
      RC_E_INVALID_ARG);
  assert_int_equal(out.set.count, 0);
  assert_null(rc_propulsion_create(&p, 0));
  assert_null(rc_propulsion_create(NULL, 3));
  rc_propulsion_destroy(NULL);
  rc_propulsion_destroy(prop);
  free(in.mem);
  free(out.mem);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(configuration_index_round_trips_over_all_nine),
      cmocka_unit_test(standard_configuration_is_e12_m12_at_index_8),
      cmocka_unit_test(invalid_configuration_has_index_minus_one),
      cmocka_unit_test(unit_names_are_e1_e2_e12_and_m1_m2_m12),
      cmocka_unit_test(configuration_parse_accepts_the_documented_forms),
      cmocka_unit_test(configuration_parse_rejects_garbage_and_leaves_output),
      cmocka_unit_test(demand_is_power_over_efficiency_plus_hotel_load),
      cmocka_unit_test(engine_shortfall_with_one_engine_degraded),
      cmocka_unit_test(motor_shortfall_with_one_failed_motor),
      cmocka_unit_test(engines_always_meet_exactly_up_to_their_worst_power),
      cmocka_unit_test(motors_short_is_the_motor_half_of_is_short),
      cmocka_unit_test(risk_is_the_weighted_fraction_of_short_particles),
      cmocka_unit_test(risk_is_zero_when_every_particle_copes),
      cmocka_unit_test(transition_copies_parameters_and_weights_unchanged),
      cmocka_unit_test(transition_integrates_running_engines_with_their_share_of_demand),
      cmocka_unit_test(transition_with_fine_rk4_agrees_with_cvode),
      cmocka_unit_test(transition_leaves_an_off_engine_leak_unchanged),
      cmocka_unit_test(transition_in_place_equals_out_of_place),
      cmocka_unit_test(transition_rejects_wrong_particle_count),
      cmocka_unit_test(transition_rejects_invalid_configuration_and_demand),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
