/* The battery_eol kind (lib/src/kinds/battery_eol.c, docs/kind_battery_eol.md):
 * its table is sound and registered, every function of the table computes
 * what the docs write down (the current from the load, the closed-form
 * aging, the least of rating, sag power and step energy, the failure
 * threshold, the wear), the vectorised step is point_step bit for bit, and a
 * scenario that sets a key out of its range or limits, or against the
 * kind's checks across keys, is refused with the key named. */
#include "unit.h"

#include <stdlib.h>
#include <string.h>

#include "reconf/kinds_builtin.h"
#include "reconf/reconf.h"

static const rc_kind_t *const kind = &rc_kind_battery_eol;

static rc_battery_eol_t get(const rc_kind_block_t *b) {
  rc_battery_eol_t u;
  memcpy(&u, b->bytes, sizeof u);
  return u;
}

static void put(rc_kind_block_t *b, const rc_battery_eol_t *u) { memcpy(b->bytes, u, sizeof *u); }

static void the_table_is_sound_and_built_in(void **state) {
  (void)state;
  const char *why = NULL;
  if (!rc_kind_valid(kind, &why)) {
    fail_msg("%s", why);
  }
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  assert_ptr_equal(rc_kinds_find(&kinds, "battery_eol"), kind);
  assert_string_equal(kind->delivers, "electrical");
  assert_string_equal(kind->capacity_unit, "kW");
  assert_int_equal(kind->states, 3);
  assert_int_equal(kind->params, 2);
  assert_string_equal(kind->state[0].label, "qmax_c");
  assert_int_equal(kind->state[0].reading, RC_READING_NORMAL);
  assert_int_equal(kind->state[1].reading, RC_READING_NONE);
  assert_string_equal(kind->param[0].label, "q_fade");
  assert_true(rc_kind_find_key(kind, "step_hours")->group_wide);
  assert_false(rc_kind_find_key(kind, "series")->group_wide);
}

/* ProgPy's cell: x0, -wq, wr, wd and qMaxThreshold are its defaults. */
static void the_defaults_are_progpys_cell(void **state) {
  (void)state;
  rc_kind_block_t b;
  kind->defaults(&b);
  const rc_battery_eol_t u = get(&b);
  assert_true(u.qmax_c == 7600.0 && u.ro_ohm == 0.117215 && u.d_s == 7e6);
  assert_true(u.q_fade_mean == 1e-2 && u.wr_mean == 1e-6 && u.wd == 1e-2);
  assert_true(u.qmax_threshold_c == 5320.0 && u.new_qmax_c == 7600.0);
  const char *why = NULL;
  assert_null(kind->check_keys(&b, &why));
  assert_true(kind->check(&b, 64, 1e3, &why));
  assert_true(kind->rating(&b) == 15.0);
}

/* One step by hand: i = load 1000 / (V series) / parallel, charge |i| T. */
static void a_step_ages_the_cells_in_closed_form(void **state) {
  (void)state;
  rc_kind_block_t b;
  kind->defaults(&b);
  const rc_battery_eol_t u = get(&b);
  const double load = 12.5, theta[2] = {0.02, 3e-6};
  const double i = load * 1000.0 / (3.6 * 96.0) / 20.0, charge = i * 0.5 * 3600.0;
  double x[3] = {7000.0, 0.2, 7.5e6};
  kind->point_step(&b, x, theta, load, 0.5, 1);
  assert_close(x[0], 7000.0 - 0.02 * charge, 1e-13, 0.0);
  assert_close(x[1], 0.2 + 3e-6 * charge, 1e-13, 0.0);
  assert_close(x[2], 7.5e6 + u.wd * charge, 1e-13, 0.0);
  /* No load, no aging; qMax held at 0 (ProgPy's state limit). */
  double y[3] = {7000.0, 0.2, 7.5e6};
  kind->point_step(&b, y, theta, 0.0, 0.0, 0);
  assert_true(y[0] == 7000.0 && y[1] == 0.2 && y[2] == 7.5e6);
  double z[3] = {10.0, 0.2, 7.5e6};
  kind->point_step(&b, z, theta, 100.0, 1.0, 1);
  assert_true(z[0] == 0.0);
}

/* capacity = min(rating, S P (V - dV) dV / Ro, S P u qMax V / T); 0 once
 * qMax < qMaxThreshold, and not at it. */
static void capacity_is_the_least_of_three_limits_until_failed(void **state) {
  (void)state;
  rc_kind_block_t b;
  kind->defaults(&b);
  const double cells = 96.0 * 20.0;
  double x[3] = {7600.0, 0.117215, 7e6};
  assert_true(kind->capacity(&b, x) == 15.0); /* the rating binds */
  x[1] = 0.5;                                 /* the sag binds */
  assert_close(kind->capacity(&b, x), cells * 3.0 * 0.6 / 0.5 / 1000.0, 1e-12, 0.0);
  rc_battery_eol_t u = get(&b);
  u.step_hours = 4.0; /* the energy binds */
  put(&b, &u);
  x[1] = 0.117215;
  assert_close(kind->capacity(&b, x), cells * 0.8 * 7600.0 * 3.6 / (4 * 3600.0) / 1000.0,
                      1e-12, 0.0);
  x[0] = 5320.0;
  assert_false(kind->failed(&b, x));
  assert_true(kind->capacity(&b, x) > 0.0);
  x[0] = nextafter(5320.0, 0.0);
  assert_true(kind->failed(&b, x));
  assert_true(kind->capacity(&b, x) == 0.0);
  assert_true(kind->worst_capacity(&b) == 0.0);
}

static void wear_is_qmax_lost_toward_the_threshold(void **state) {
  (void)state;
  rc_kind_block_t b;
  kind->defaults(&b);
  double fresh = 0.0, worn = 0.0;
  assert_true(kind->wear_range(&b, 0, &fresh, &worn));
  assert_true(fresh == 7600.0 && worn == 5320.0);
  assert_false(kind->wear_range(&b, 1, &fresh, &worn));
  assert_false(kind->wear_range(&b, 2, &fresh, &worn));
  const double x[3] = {7600.0 - 0.25 * 2280.0, 1.0, 1e9};
  assert_close(rc_kind_unit_wear(kind, &b, x), 0.25, 1e-12, 0.0);
}

/* The step-0 state bounds what the pack can deliver (qMax only falls, Ro
 * only grows), also when it starts above a new cell's qMax. */
static void new_capacity_bounds_the_pack(void **state) {
  (void)state;
  rc_kind_block_t b;
  kind->defaults(&b);
  rc_battery_eol_t u = get(&b);
  u.step_hours = 4.0; /* energy-limited: qMax matters */
  put(&b, &u);
  const double x0[3] = {u.qmax_c, u.ro_ohm, u.d_s};
  assert_true(kind->new_capacity(&b) == kind->capacity(&b, x0));
  u.qmax_c = 5000.0; /* starts failed: bounded by a cell at the threshold */
  put(&b, &u);
  const double at[3] = {7600.0, u.ro_ohm, u.d_s};
  assert_true(kind->new_capacity(&b) <= kind->capacity(&b, at));
  assert_true(kind->new_capacity(&b) > 0.0);
}

/* The group's step over particles of two packs is point_step, bit for bit. */
static void the_vectorised_step_is_point_step(void **state) {
  (void)state;
  enum { N = 5 };
  rc_kind_block_t b[2];
  kind->defaults(&b[0]);
  kind->defaults(&b[1]);
  rc_battery_eol_t u = get(&b[1]);
  u.series = 48, u.parallel = 7;
  put(&b[1], &u);
  double x[2][3][N], theta[2][2][N], load[2][N], frac[2][N];
  rc_kind_step_t s = {.count = N, .units = 2, .running = {1, 1}};
  for (size_t k = 0; k < 2; k++) {
    for (size_t i = 0; i < N; i++) {
      x[k][0][i] = 7600.0 - 100.0 * (double)i, x[k][1][i] = 0.12 + 0.01 * (double)i;
      x[k][2][i] = 7e6;
      theta[k][0][i] = 0.01 * (double)(i + 1), theta[k][1][i] = 1e-6 * (double)(k + 1);
      load[k][i] = 3.0 * (double)i, frac[k][i] = 0.5;
    }
    for (size_t d = 0; d < 3; d++) {
      s.state[k][d] = x[k][d];
    }
    s.param[k][0] = theta[k][0], s.param[k][1] = theta[k][1];
    s.load[k] = load[k], s.fraction[k] = frac[k];
  }
  double want[2][N][3];
  for (size_t k = 0; k < 2; k++) {
    for (size_t i = 0; i < N; i++) {
      double p[3] = {x[k][0][i], x[k][1][i], x[k][2][i]};
      const double th[2] = {theta[k][0][i], theta[k][1][i]};
      kind->point_step(&b[k], p, th, load[k][i], frac[k][i], 1);
      memcpy(want[k][i], p, sizeof p);
    }
  }
  const rc_kind_block_t *blocks[2] = {&b[0], &b[1]};
  assert_null(kind->create);
  assert_int_equal(kind->step(NULL, blocks, &s), RC_OK);
  for (size_t k = 0; k < 2; k++) {
    for (size_t i = 0; i < N; i++) {
      for (size_t d = 0; d < 3; d++) {
        assert_memory_equal(&x[k][d][i], &want[k][i][d], sizeof(double));
      }
    }
  }
  assert_true(x[0][0][0] == 7600.0); /* no load, no aging */
  assert_true(x[1][0][1] < 7500.0);
}

/* A scenario whose engine group is made of packs. */
static rc_status_t parse(const char *extra, rc_scenario_error_t *err, rc_scenario_t *s) {
  char text[1024];
  snprintf(text, sizeof text, "[engine]\nkind = battery_eol\nunits = B1, B2\n%s", extra);
  rc_scenario_default(s);
  return rc_scenario_parse(s, text, err);
}

static void a_scenario_refuses_bad_keys_naming_them(void **state) {
  (void)state;
  rc_scenario_t *s = malloc(sizeof *s);
  assert_non_null(s);
  rc_scenario_error_t err;
  if (parse("parallel = 10\n[engine.B2]\nqmax_c = 7000\n", &err, s) != RC_OK) {
    fail_msg("[%s] %s: %s", err.section, err.key, err.message);
  }
  assert_ptr_equal(s->system.group[0].kind, kind);
  assert_true(get(&s->system.unit[0].model).parallel == 10.0);
  assert_true(get(&s->system.unit[1].model).qmax_c == 7000.0);
  static const struct {
    const char *text, *key, *message;
  } bad[] = {
      {"series = 0\n", "series", "must be > 0"},
      {"series = 1e5\n", "series", "outside the model's limits"},
      {"series = 2.5\n", "series", "whole number"},
      {"parallel = 0.5\n", "parallel", "outside the model's limits"},
      {"parallel = 3.5\n", "parallel", "whole number"},
      {"usable_fraction = 1.5\n", "usable_fraction", "must be in (0, 1]"},
      {"q_fade_mean = -1\n", "q_fade_mean", "must be >= 0"},
      {"ro_ohm = 0\n", "ro_ohm", "must be > 0"},
      {"max_sag_v = 2\n", "max_sag_v", "half the cell voltage"},
      {"qmax_threshold_c = 8000\n", "qmax_threshold_c", "below new_qmax_c"},
      {"[engine.B1]\nstep_hours = 2\n", "step_hours", "group-wide"},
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

/* Through the public key setter (reconf-kind's): the same refusals. */
static void one_key_is_set_and_checked_as_a_scenario_does(void **state) {
  (void)state;
  rc_kind_block_t b, before;
  kind->defaults(&b);
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_set_kind_key(kind, &b, "series", " 48 ", &err), RC_OK);
  assert_true(get(&b).series == 48.0);
  before = b;
  assert_int_equal(rc_scenario_set_kind_key(kind, &b, "series", "-1", &err), RC_E_INVALID_ARG);
  assert_string_equal(err.key, "series");
  assert_string_equal(err.section, "battery_eol");
  assert_int_equal(rc_scenario_set_kind_key(kind, &b, "series", "x", &err), RC_E_PARSE);
  assert_int_equal(rc_scenario_set_kind_key(kind, &b, "series", "1, 2", &err), RC_E_INVALID_ARG);
  assert_int_equal(rc_scenario_set_kind_key(kind, &b, "alpha_mean", "1", &err),
                   RC_E_UNKNOWN_KEY);
  assert_memory_equal(&b, &before, sizeof b);
  assert_int_equal(rc_scenario_check_kind_unit(kind, &b, 10, 20.0, &err), RC_OK);
  assert_int_equal(rc_scenario_set_kind_key(kind, &b, "max_sag_v", "1.9", &err), RC_OK);
  assert_int_equal(rc_scenario_check_kind_unit(kind, &b, 10, 20.0, &err), RC_E_INVALID_ARG);
  assert_string_equal(err.key, "max_sag_v");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_table_is_sound_and_built_in),
      cmocka_unit_test(the_defaults_are_progpys_cell),
      cmocka_unit_test(a_step_ages_the_cells_in_closed_form),
      cmocka_unit_test(capacity_is_the_least_of_three_limits_until_failed),
      cmocka_unit_test(wear_is_qmax_lost_toward_the_threshold),
      cmocka_unit_test(new_capacity_bounds_the_pack),
      cmocka_unit_test(the_vectorised_step_is_point_step),
      cmocka_unit_test(a_scenario_refuses_bad_keys_naming_them),
      cmocka_unit_test(one_key_is_set_and_checked_as_a_scenario_does),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
