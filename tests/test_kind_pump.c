/* The centrifugal_pump kind (lib/src/kinds/centrifugal_pump.c,
 * docs/kind_centrifugal_pump.md): its table is sound but for its stage
 * ("flow", which the stage names do not hold yet), its functions agree with
 * each other (vectorised step == point_step, capacity_add == capacity,
 * running_set == failed), its four limits fail it, its closed forms are
 * what the docs say, and its keys refuse values out of range by name. */
#include "unit.h"

#include <math.h>
#include <string.h>

#include "reconf/reconf.h"
#include "reconf/kinds_builtin.h"

static const rc_kind_t *const K = &rc_kind_centrifugal_pump;

static void fresh(rc_kind_block_t *b, double *x) {
  K->defaults(b);
  for (size_t d = 0; d < K->states; d++) {
    x[d] = rc_kind_value(b, K->state[d].initial_offset);
  }
}

static void the_table_is_sound(void **state) {
  (void)state;
  const char *why = NULL;
  if (!rc_kind_valid(K, &why)) {
    fail_msg("%s", why);
  }
  assert_int_equal(K->states, 8);
  assert_int_equal(K->params, 3);
  assert_string_equal(K->capacity_unit, "m^3/h");
  assert_string_equal(K->delivers, "flow");
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  assert_ptr_equal(rc_kinds_find(&kinds, "centrifugal_pump"), K);
  rc_kind_block_t b;
  K->defaults(&b);
  assert_null(K->check_keys(&b, &why));
  assert_true(K->check(&b, 40, 1e4, &why));
}

static void a_new_pump_delivers_its_rating_and_wears_with_flow(void **state) {
  (void)state;
  rc_kind_block_t b;
  double x[RC_KIND_MAX_STATES];
  fresh(&b, x);
  const double cap = K->capacity(&b, x);
  assert_true(cap > 380.0 && cap < 420.0); /* ProgPy's pump: about 0.11 m^3/s */
  assert_true(K->rating(&b) == K->new_capacity(&b));
  assert_true(K->worst_capacity(&b) == 0.0);
  assert_false(K->failed(&b, x));
  const double theta[3] = {7e-5, 6e-13, 8e-13};
  double y[RC_KIND_MAX_STATES];
  memcpy(y, x, sizeof y);
  K->point_step(&b, y, theta, 300.0, 1.0, 1);
  /* A falls linearly: wA Q^2 over the step, Q = Qout + QLeak. */
  const rc_centrifugal_pump_t u = rc_centrifugal_pump_get(&b);
  const double q = 300.0 / 3600.0 - u.leak_c * sqrt(u.discharge_pa - u.suction_pa);
  assert_close(y[0], x[0] - theta[0] * q * q * u.step_hours * 3600.0, 1e-12, 0.0);
  assert_close(y[7], 300.0, 1e-12, 0.0);
  assert_true(y[1] > x[1] && y[2] > x[2]); /* bearings wear */
  /* r grows as exp(wr * trapezoid of w^2): log ratios in proportion to the rates */
  assert_close(log(y[1] / x[1]) / log(y[2] / x[2]), theta[1] / theta[2], 1e-9, 0.0);
  assert_true(y[3] > u.ambient_k && y[4] > u.ambient_k && y[5] > u.ambient_k);
  assert_true(y[6] > 0.0 && y[6] < u.max_speed_rad_s);
  /* Off, or no load: nothing wears, it stands still. */
  double z[RC_KIND_MAX_STATES];
  memcpy(z, y, sizeof z);
  K->point_step(&b, z, theta, 300.0, 1.0, 0);
  assert_memory_equal(z, y, 6 * sizeof(double));
  assert_true(z[6] == 0.0 && z[7] == 0.0);
  memcpy(z, y, sizeof z);
  K->point_step(&b, z, theta, 0.0, 0.0, 1);
  assert_memory_equal(z, y, 6 * sizeof(double));
  /* More than its capacity: flat out at the speed limit, delivering less. */
  memcpy(z, x, sizeof z);
  K->point_step(&b, z, theta, 1e4, 1.0, 1);
  assert_close(z[6], u.max_speed_rad_s, 1e-12, 0.0);
  assert_true(z[7] <= cap && z[7] > 0.9 * cap);
  /* Wear: A's and the bearings' ranges. */
  double lo = 0, hi = 0;
  assert_true(K->wear_range(&b, 0, &lo, &hi) && lo == u.area && hi == u.area_limit);
  assert_true(K->wear_range(&b, 2, &lo, &hi) && lo == u.r_thrust && hi > lo);
  assert_true(K->wear_range(&b, 1, &lo, &hi) && lo == u.r_radial && hi > lo);
  assert_false(K->wear_range(&b, 3, &lo, &hi));
  assert_true(rc_kind_unit_wear(K, &b, y) > 0.0 && rc_kind_unit_wear(K, &b, x) == 0.0);
}

static void each_limit_fails_the_pump(void **state) {
  (void)state;
  rc_kind_block_t b;
  double x[RC_KIND_MAX_STATES];
  fresh(&b, x);
  const rc_centrifugal_pump_t u = rc_centrifugal_pump_get(&b);
  const size_t dim[4] = {0, 3, 4, 5};
  const double at[4] = {u.area_limit, u.thrust_limit_k, u.radial_limit_k, u.oil_limit_k};
  const double near[4] = {u.area_limit * 1.0001, u.thrust_limit_k - 0.01,
                          u.radial_limit_k - 0.01, u.oil_limit_k - 0.01};
  for (int i = 0; i < 4; i++) {
    double y[RC_KIND_MAX_STATES];
    memcpy(y, x, sizeof y);
    y[dim[i]] = near[i];
    assert_false(K->failed(&b, y));
    y[dim[i]] = at[i];
    assert_true(K->failed(&b, y));
    assert_true(K->capacity(&b, y) == 0.0);
  }
  /* The impeller reaches its limit within a step: it stops there. */
  double y[RC_KIND_MAX_STATES];
  memcpy(y, x, sizeof y);
  const double fast[3] = {1.0, 0.0, 0.0};
  K->point_step(&b, y, fast, 300.0, 1.0, 1);
  assert_true(y[0] == u.area_limit && K->failed(&b, y));
  memcpy(y, x, sizeof y);
  K->point_step(&b, y, fast, 1e4, 1.0, 1); /* the same, flat out */
  assert_true(y[0] == u.area_limit && K->failed(&b, y));
  /* A hot bearing limits the speed, hence the capacity, before it fails. */
  memcpy(y, x, sizeof y);
  y[2] = 4e-6;
  assert_true(K->capacity(&b, y) < K->capacity(&b, x));
  memcpy(y, x, sizeof y);
  const double hot[3] = {0.0, 0.0, 1e-9};
  K->point_step(&b, y, hot, 300.0, 1.0, 1);
  assert_true(K->failed(&b, y) && y[3] >= u.thrust_limit_k);
  const double before = y[3];
  K->point_step(&b, y, hot, 0.0, 0.0, 0); /* stays failed */
  assert_true(K->failed(&b, y) && y[3] == before);
}

enum { N = 7 };

static void the_vectorised_forms_are_the_point_forms(void **state) {
  (void)state;
  rc_kind_block_t b;
  double x0[RC_KIND_MAX_STATES];
  fresh(&b, x0);
  const rc_kind_block_t *blocks[1] = {&b};
  double rows[RC_KIND_MAX_STATES][N], th[3][N], load[N], frac[N];
  const double loads[N] = {0.0, 150.0, 300.0, 380.0, 1e4, 300.0, 300.0};
  for (size_t i = 0; i < N; i++) {
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      rows[d][i] = x0[d];
    }
    rows[0][i] -= 0.4 * (double)i; /* worn impellers */
    th[0][i] = 1e-5 * (double)(i + 1);
    th[1][i] = 1e-13 * (double)(i + 1);
    th[2][i] = 2e-13 * (double)(i + 1);
    load[i] = loads[i];
    frac[i] = 1.0;
  }
  rows[3][6] = 400.0; /* failed hot */
  double expect[N][RC_KIND_MAX_STATES];
  for (size_t i = 0; i < N; i++) {
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      expect[i][d] = rows[d][i];
    }
    const double theta[3] = {th[0][i], th[1][i], th[2][i]};
    K->point_step(&b, expect[i], theta, load[i], 1.0, 1);
  }
  double acc[N] = {0}, point_cap[N];
  unsigned mask[N] = {0};
  const double *cx[RC_KIND_MAX_STATES];
  for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
    cx[d] = rows[d];
  }
  K->capacity_add(&b, cx, N, acc);
  K->running_set(&b, cx, N, 2u, mask);
  for (size_t i = 0; i < N; i++) {
    double xi[RC_KIND_MAX_STATES];
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      xi[d] = rows[d][i];
    }
    point_cap[i] = K->capacity(&b, xi);
    assert_true(acc[i] == point_cap[i]);
    assert_int_equal(mask[i], K->failed(&b, xi) ? 0u : 4u);
  }
  rc_kind_step_t s = {.count = N, .units = 1};
  for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
    s.state[0][d] = rows[d];
  }
  for (size_t d = 0; d < 3; d++) {
    s.param[0][d] = th[d];
  }
  s.load[0] = load;
  s.fraction[0] = frac;
  s.running[0] = 1;
  assert_int_equal(K->step(NULL, blocks, &s), RC_OK);
  for (size_t i = 0; i < N; i++) {
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      assert_true(rows[d][i] == expect[i][d]);
    }
  }
}

static void keys_out_of_range_are_refused_by_name(void **state) {
  (void)state;
  static const char *const bad[][2] = {
      {"step_hours", "0"},           {"step_hours", "1e5"},
      {"flow_coefficient", "-1"},    {"impeller_area", "0"},
      {"thrust_limit_k", "5000"},    {"w_a_mean", "-1e-5"},
      {"w_thrust_sd", "1"},          {"temperature_reading_sd_k", "0"},
      {"discharge_pressure_pa", "nan"}, {"max_speed_rad_s", "1e9"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    rc_kind_block_t b;
    K->defaults(&b);
    rc_scenario_error_t err;
    memset(&err, 0, sizeof err);
    assert_int_not_equal(rc_scenario_set_kind_key(K, &b, bad[i][0], bad[i][1], &err), RC_OK);
    if (strstr(err.key, bad[i][0]) == NULL && strstr(err.message, bad[i][0]) == NULL) {
      fail_msg("%s = %s: the error names '%s' / '%s'", bad[i][0], bad[i][1], err.key,
               err.message);
    }
  }
  /* Across keys: the key at fault is named. */
  static const char *const cross[][3] = {
      {"suction_pressure_pa", "1e6", "discharge_pressure_pa"},
      {"impeller_area_limit", "13", "impeller_area_limit"},
      {"oil_limit_k", "280", "oil_limit_k"},
      {"r_thrust", "1e-4", "max_speed_rad_s"},
      {"impeller_area", "1", "impeller_area_limit"},
  };
  for (size_t i = 0; i < sizeof cross / sizeof cross[0]; i++) {
    rc_kind_block_t b;
    K->defaults(&b);
    rc_scenario_error_t err;
    assert_int_equal(rc_scenario_set_kind_key(K, &b, cross[i][0], cross[i][1], &err), RC_OK);
    const char *why = NULL;
    const char *key = K->check_keys(&b, &why);
    assert_non_null(key);
    assert_string_equal(key, cross[i][2]);
    assert_int_equal(rc_scenario_check_kind_unit(K, &b, 10, 400.0, &err), RC_E_INVALID_ARG);
    assert_non_null(strstr(err.key, cross[i][2]));
  }
  /* A pump that cannot lift the head at its speed limit. */
  rc_kind_block_t b;
  K->defaults(&b);
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_set_kind_key(K, &b, "max_speed_rad_s", "100", &err), RC_OK);
  const char *why = NULL;
  assert_string_equal(K->check_keys(&b, &why), "max_speed_rad_s");
  assert_non_null(strstr(why, "cannot lift"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_table_is_sound),
      cmocka_unit_test(a_new_pump_delivers_its_rating_and_wears_with_flow),
      cmocka_unit_test(each_limit_fails_the_pump),
      cmocka_unit_test(the_vectorised_forms_are_the_point_forms),
      cmocka_unit_test(keys_out_of_range_are_refused_by_name),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
