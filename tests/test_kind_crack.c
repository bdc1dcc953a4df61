/* The paris_crack kind (lib/src/kinds/paris_crack.c, docs/kind_paris_crack.md):
 * its table is sound and registered, the step is Paris' law in closed form
 * (m = 3 by hand, m = 2 an exponential, m < 2, no load, a crack that runs
 * away), capacity and failure follow the crack limit (strictly beyond it),
 * the vectorised forms are the point forms bit for bit, and a scenario that
 * sets a key out of its range or limits is refused with the key named. */
#include "unit.h"

#include <stdlib.h>
#include <string.h>

#include "reconf/kinds_builtin.h"
#include "reconf/reconf.h"

static const rc_kind_t *const kind = &rc_kind_paris_crack;

static rc_paris_crack_t get(const rc_kind_block_t *b) {
  rc_paris_crack_t u;
  memcpy(&u, b->bytes, sizeof u);
  return u;
}

static void put(rc_kind_block_t *b, const rc_paris_crack_t *u) { memcpy(b->bytes, u, sizeof *u); }

static void the_table_is_sound_and_built_in(void **state) {
  (void)state;
  const char *why = NULL;
  if (!rc_kind_valid(kind, &why)) {
    fail_msg("%s", why);
  }
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  assert_ptr_equal(rc_kinds_find(&kinds, "paris_crack"), kind);
  assert_string_equal(kind->delivers, "shaft");
  assert_int_equal(kind->states, 1);
  assert_int_equal(kind->params, 1);
  assert_string_equal(kind->param[0].label, "c");
  assert_int_equal(kind->state[0].reading, RC_READING_NORMAL);
  assert_true(rc_kind_find_key(kind, "step_hours")->group_wide);
  rc_kind_block_t b;
  kind->defaults(&b);
  const rc_paris_crack_t u = get(&b);
  assert_true(u.c_mean == 6.9e-12 && u.paris_m == 3.0 && u.crack_limit_m == 5e-3);
  assert_true(kind->rating(&b) == 10.0 && kind->new_capacity(&b) == 10.0);
  assert_true(kind->worst_capacity(&b) == 0.0);
  assert_true(kind->check(&b, 64, 100.0, &why));
}

/* m = 3: a^(-1/2) falls by (1/2) c (Y dS sqrt(pi))^3 N. */
static void the_step_is_paris_law_in_closed_form(void **state) {
  (void)state;
  rc_kind_block_t b;
  kind->defaults(&b);
  const rc_paris_crack_t u = get(&b);
  const double c = 8e-12, load = 7.0, a0 = 2e-3;
  const double n = u.cycles_per_hour * u.step_hours;
  const double k = c * pow(u.geometry_factor * u.stress_per_kw * load * sqrt(UNIT_PI), 3.0);
  const double want = pow(pow(a0, -0.5) - 0.5 * k * n, -2.0);
  double x = a0;
  kind->point_step(&b, &x, &c, load, 1.0, 1);
  assert_close(x, want, 1e-12, 0.0);
  assert_true(x > a0);
  /* No load, no growth. */
  x = a0;
  kind->point_step(&b, &x, &c, 0.0, 0.0, 0);
  assert_true(x == a0);
  /* m = 2: a e^(c (Y dS)^2 pi N). */
  rc_paris_crack_t v = u;
  v.paris_m = 2.0;
  put(&b, &v);
  x = a0;
  kind->point_step(&b, &x, &c, load, 1.0, 1);
  const double ys = u.geometry_factor * u.stress_per_kw * load;
  assert_close(x, a0 * exp(c * ys * ys * UNIT_PI * n), 1e-12, 0.0);
  /* m = 1: a^(1/2) grows by (1/2) c Y dS sqrt(pi) N. */
  v.paris_m = 1.0;
  put(&b, &v);
  x = a0;
  kind->point_step(&b, &x, &c, load, 1.0, 1);
  const double root = sqrt(a0) + 0.5 * c * ys * sqrt(UNIT_PI) * n;
  assert_close(x, root * root, 1e-12, 0.0);
}

/* With m > 2 a crack runs away in finite time: held at 1 m, failed, and
 * no longer grown. */
static void a_runaway_crack_is_held_and_failed(void **state) {
  (void)state;
  rc_kind_block_t b;
  kind->defaults(&b);
  const double c = 1e-6;
  double x = 4e-3;
  kind->point_step(&b, &x, &c, 10.0, 1.0, 1);
  assert_true(x == 1.0);
  assert_true(kind->failed(&b, &x));
  kind->point_step(&b, &x, &c, 10.0, 1.0, 1);
  assert_true(x == 1.0);
  const char *why = NULL;
  assert_false(kind->check(&b, 10, 1e300, &why)); /* dK^m overflows */
  assert_non_null(strstr(why, "overflows"));
  /* As a scenario checks a unit: the key whose default makes it work, or
   * none when no default alone does. */
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_check_kind_unit(kind, &b, 10, 1e300, &err), RC_E_INVALID_ARG);
  assert_string_equal(err.key, "");
  assert_non_null(strstr(err.message, "overflows"));
  assert_int_equal(rc_scenario_set_kind_key(kind, &b, "paris_m", "10", &err), RC_OK);
  assert_int_equal(rc_scenario_check_kind_unit(kind, &b, 10, 1e35, &err), RC_E_INVALID_ARG);
  assert_string_equal(err.key, "paris_m");
  assert_non_null(strstr(err.message, "the kind's default works"));
}

/* Failed strictly beyond crack_limit (ProgPy's CGF); wear a / limit. */
static void capacity_and_failure_follow_the_crack_limit(void **state) {
  (void)state;
  rc_kind_block_t b;
  kind->defaults(&b);
  double a[4] = {0.0, 2.5e-3, 5e-3, nextafter(5e-3, 1.0)};
  const int down[4] = {0, 0, 0, 1};
  double acc[4] = {1.0, 1.0, 1.0, 1.0};
  unsigned mask[4] = {0, 0, 0, 0};
  const double *rows[1] = {a};
  kind->capacity_add(&b, rows, 4, acc);
  kind->running_set(&b, rows, 4, 3, mask);
  for (size_t i = 0; i < 4; i++) {
    assert_int_equal(kind->failed(&b, &a[i]) != 0, down[i]);
    assert_true(kind->capacity(&b, &a[i]) == (down[i] ? 0.0 : 10.0));
    assert_true(acc[i] == 1.0 + kind->capacity(&b, &a[i]));
    assert_int_equal(mask[i], down[i] ? 0u : 1u << 3);
  }
  double fresh = 1.0, worn = 0.0;
  assert_true(kind->wear_range(&b, 0, &fresh, &worn));
  assert_true(fresh == 0.0 && worn == 5e-3);
  assert_close(rc_kind_unit_wear(kind, &b, &a[1]), 0.5, 1e-12, 0.0);
}

static void the_vectorised_step_is_point_step(void **state) {
  (void)state;
  enum { N = 6 };
  rc_kind_block_t b[2];
  kind->defaults(&b[0]);
  kind->defaults(&b[1]);
  rc_paris_crack_t u = get(&b[1]);
  u.paris_m = 2.5, u.stress_per_kw = 14.0;
  put(&b[1], &u);
  double x[2][N], c[2][N], load[2][N], frac[2][N], want[2][N];
  rc_kind_step_t s = {.count = N, .units = 2, .running = {1, 1}};
  for (size_t k = 0; k < 2; k++) {
    for (size_t i = 0; i < N; i++) {
      x[k][i] = 1e-3 * (double)(i + 1);
      c[k][i] = 5e-12 * (double)(k + 1);
      load[k][i] = 2.0 * (double)i, frac[k][i] = 0.5;
      want[k][i] = x[k][i];
      kind->point_step(&b[k], &want[k][i], &c[k][i], load[k][i], frac[k][i], 1);
    }
    s.state[k][0] = x[k], s.param[k][0] = c[k], s.load[k] = load[k], s.fraction[k] = frac[k];
  }
  const rc_kind_block_t *blocks[2] = {&b[0], &b[1]};
  assert_int_equal(kind->step(NULL, blocks, &s), RC_OK);
  assert_memory_equal(x, want, sizeof x);
  assert_true(x[0][0] == 1e-3 && x[1][3] > 4e-3);
}

static rc_status_t parse(const char *extra, rc_scenario_error_t *err, rc_scenario_t *s) {
  char text[1024];
  snprintf(text, sizeof text, "[motor]\nkind = paris_crack\nunits = D1, D2\n%s", extra);
  rc_scenario_default(s);
  return rc_scenario_parse(s, text, err);
}

static void a_scenario_refuses_bad_keys_naming_them(void **state) {
  (void)state;
  rc_scenario_t *s = malloc(sizeof *s);
  assert_non_null(s);
  rc_scenario_error_t err;
  if (parse("rated_power_kw = 200\n[motor.D2]\ncrack_m = 3e-3\n", &err, s) != RC_OK) {
    fail_msg("[%s] %s: %s", err.section, err.key, err.message);
  }
  assert_ptr_equal(s->system.group[1].kind, kind);
  assert_true(get(&s->system.unit[3].model).crack_m == 3e-3);
  assert_int_equal(rc_scenario_validate(s, &err), RC_OK);
  static const struct {
    const char *text, *key, *message;
  } bad[] = {
      {"crack_m = 0\n", "crack_m", "must be > 0"},
      {"crack_m = 2\n", "crack_m", "outside the model's limits"},
      {"paris_m = 11\n", "paris_m", "outside the model's limits"},
      {"c_mean = -1e-12\n", "c_mean", "must be >= 0"},
      {"geometry_factor = 0\n", "geometry_factor", "must be > 0"},
      {"cycles_per_hour = 1e10\n", "cycles_per_hour", "outside the model's limits"},
      {"[motor.D1]\nstep_hours = 2\n", "step_hours", "group-wide"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    assert_int_equal(parse(bad[i].text, &err, s), RC_E_INVALID_ARG);
    assert_string_equal(err.key, bad[i].key);
    if (strstr(err.message, bad[i].message) == NULL) {
      fail_msg("%s: \"%s\" lacks \"%s\"", bad[i].key, err.message, bad[i].message);
    }
  }
  free(s);
}

/* rc_scenario_set_kind_key on a list (a boost leak's Table 3 columns,
 * which share one length): the same length is taken, another refused. */
static void a_list_key_keeps_the_length_it_shares(void **state) {
  (void)state;
  rc_kind_block_t b;
  rc_kind_boost_leak.defaults(&b);
  const size_t n = rc_boost_leak_get(&b).engine.vibration_points;
  char text[512] = "", item[32];
  for (size_t i = 0; i < n; i++) {
    snprintf(item, sizeof item, "%s%zu", i ? ", " : "", 100 * (i + 1));
    strncat(text, item, sizeof text - strlen(text) - 1);
  }
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_set_kind_key(&rc_kind_boost_leak, &b, "vibration_speed_rpm", text,
                                            &err),
                   RC_OK);
  assert_true(rc_boost_leak_get(&b).engine.vibration_speed_rpm[n - 1] == 100.0 * (double)n);
  assert_int_equal(rc_scenario_set_kind_key(&rc_kind_boost_leak, &b, "vibration_speed_rpm", "1, 2",
                                            &err),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(err.message, "vibration_factor"));
  assert_int_equal(rc_scenario_set_kind_key(&rc_kind_boost_leak, &b, "vibration_factor", "1,,2",
                                            &err),
                   RC_E_PARSE);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_table_is_sound_and_built_in),
      cmocka_unit_test(the_step_is_paris_law_in_closed_form),
      cmocka_unit_test(a_runaway_crack_is_held_and_failed),
      cmocka_unit_test(capacity_and_failure_follow_the_crack_limit),
      cmocka_unit_test(the_vectorised_step_is_point_step),
      cmocka_unit_test(a_scenario_refuses_bad_keys_naming_them),
      cmocka_unit_test(a_list_key_keeps_the_length_it_shares),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
