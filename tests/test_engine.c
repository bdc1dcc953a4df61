/* Engine surrogate and leak ODE (reconf/engine.h), Eq. 16, Tables 2-4 and
 * the reference scenario's surrogate. Expected values come from the page's
 * formulas written out here with the page's numbers, and, for the ODE, from
 * a closed-form case and an independent fine-step RK4 integration. */
#include "unit.h"

#include <string.h>

#include "reconf/engine.h"

/* The reference scenario's engine numbers, typed from the page. */
#define P_RATED_KW 108.0
#define F_MIN 0.25
#define A_C 0.002
#define A_MAX 0.01
#define DP_RATED 1.0e5
#define P_AMB 1.01325e5
#define STEP_S (3.5 * 3600.0)

/* The leak integrator the tests' parameters use: main runs the whole group
 * once per integrator, CVODE (the reference) and the Dormand-Prince pair
 * (the default), so every property below holds for both. */
static rc_leak_integrator_t integrator_under_test = RC_LEAK_INTEGRATOR_CVODE;

static rc_engine_params_t defaults(void) {
  rc_engine_params_t p;
  rc_engine_params_default(&p);
  p.integrator = integrator_under_test;
  return p;
}

/* --- Independent model, straight from the page --- */

static double ref_g(double a) { return 1.0 / (1.0 + a / A_C); }
static double ref_pmax(double a) { return P_RATED_KW * (F_MIN + (1.0 - F_MIN) * ref_g(a)); }

/* A vibration table and the speed range it is read over. */
typedef struct {
  const double *x, *y;
  int rows;
  double idle_rpm, range_rpm;
} ref_table_t;

static const double TABLE3_X[] = {0.0, 800.0, 1000.0, 1800.0, 2000.0, 2500.0};
static const double TABLE3_Y[] = {0.0, 0.1, 0.3, 0.1, 0.5, 1.0};
static const ref_table_t TABLE3 = {TABLE3_X, TABLE3_Y, 6, 1000.0, 800.0};

/* A table by linear interpolation, clamped outside. */
static double ref_table(const ref_table_t *t, double n_rpm) {
  if (n_rpm <= t->x[0]) {
    return t->y[0];
  }
  for (int i = 1; i < t->rows; i++) {
    if (n_rpm <= t->x[i]) {
      return t->y[i - 1] + (t->y[i] - t->y[i - 1]) * (n_rpm - t->x[i - 1]) / (t->x[i] - t->x[i - 1]);
    }
  }
  return t->y[t->rows - 1];
}

/* Table 3. */
static double ref_fn(double n_rpm) { return ref_table(&TABLE3, n_rpm); }

/* dA/dt for a running engine with power share `share_kw`, table `t`. */
static double ref_rate_on(const ref_table_t *t, double a, double share_kw, double c_p,
                          double c_n) {
  if (a >= A_MAX) {
    return 0.0;
  }
  const double g = ref_g(a);
  double u = share_kw / ref_pmax(a);
  u = u < 1.0 ? u : 1.0;
  const double p_int = P_AMB + DP_RATED * u * g;
  const double boost = (p_int * p_int - P_AMB * P_AMB) / P_AMB;
  return c_p * (boost > 0.0 ? boost : 0.0) + c_n * ref_table(t, t->idle_rpm + t->range_rpm * u);
}

static double ref_rate(double a, double share_kw, double c_p, double c_n) {
  return ref_rate_on(&TABLE3, a, share_kw, c_p, c_n);
}

/* Classical RK4 with `steps` equal steps, held at A_max once reached. */
static double ref_rk4_on(const ref_table_t *t, double a, double share_kw, double c_p, double c_n,
                         double t_end, long steps) {
  const double h = t_end / (double)steps;
  for (long i = 0; i < steps; i++) {
    double k1 = ref_rate_on(t, a, share_kw, c_p, c_n);
    double k2 = ref_rate_on(t, a + 0.5 * h * k1, share_kw, c_p, c_n);
    double k3 = ref_rate_on(t, a + 0.5 * h * k2, share_kw, c_p, c_n);
    double k4 = ref_rate_on(t, a + h * k3, share_kw, c_p, c_n);
    a += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    a = a < A_MAX ? a : A_MAX;
  }
  return a;
}

static double ref_rk4(double a, double share_kw, double c_p, double c_n, double t_end,
                      long steps) {
  return ref_rk4_on(&TABLE3, a, share_kw, c_p, c_n, t_end, steps);
}

/* A converged reference: the step count is doubled until two results agree
 * far below the tolerances the solver is held to. */
static double ref_leak_on(const ref_table_t *t, double a0, double share_kw, double c_p,
                          double c_n, double t_end) {
  long steps = 4096;
  double coarse = ref_rk4_on(t, a0, share_kw, c_p, c_n, t_end, steps);
  for (int round = 0; round < 8; round++) {
    steps *= 2;
    double fine = ref_rk4_on(t, a0, share_kw, c_p, c_n, t_end, steps);
    if (fabs(fine - coarse) <= 1e-13 * fabs(fine)) {
      return fine;
    }
    coarse = fine;
  }
  fail_msg("RK4 reference did not converge");
  return NAN;
}

static double ref_leak(double a0, double share_kw, double c_p, double c_n, double t_end) {
  return ref_leak_on(&TABLE3, a0, share_kw, c_p, c_n, t_end);
}

/* --- Defaults and the algebraic surrogate --- */

static void default_params_are_the_reference_values(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  assert_true(p.rated_power_kw == P_RATED_KW);
  assert_true(p.min_power_fraction == F_MIN);
  assert_true(p.critical_leak_area_m2 == A_C);
  assert_true(p.max_leak_area_m2 == A_MAX);
  assert_true(p.boost_pressure_pa == DP_RATED);
  assert_true(p.ambient_pressure_pa == P_AMB);
  assert_true(p.idle_speed_rpm == 1000.0);
  assert_true(p.speed_range_rpm == 800.0);
  assert_true(p.operating_hours == 3.5);
  assert_int_equal(p.vibration_points, 6);
  const double x[] = {0.0, 800.0, 1000.0, 1800.0, 2000.0, 2500.0};
  const double y[] = {0.0, 0.1, 0.3, 0.1, 0.5, 1.0};
  for (int i = 0; i < 6; i++) {
    assert_true(p.vibration_speed_rpm[i] == x[i]);
    assert_true(p.vibration_factor[i] == y[i]);
  }
  assert_true(p.rel_tol > 0.0 && p.rel_tol <= 1e-4);
  assert_true(p.abs_tol_m2 > 0.0 && p.abs_tol_m2 <= 1e-8);
}

static void vibration_factor_is_exact_at_table_3_points(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  const double x[] = {0.0, 800.0, 1000.0, 1800.0, 2000.0, 2500.0};
  const double y[] = {0.0, 0.1, 0.3, 0.1, 0.5, 1.0};
  for (int i = 0; i < 6; i++) {
    assert_close(rc_engine_vibration_factor(&p, x[i]), y[i], 1e-15, 0.0);
  }
}

static void vibration_factor_interpolates_linearly_between_points(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  /* Midpoints of every segment. */
  assert_close(rc_engine_vibration_factor(&p, 400.0), 0.05, 1e-14, 0.0);
  assert_close(rc_engine_vibration_factor(&p, 900.0), 0.2, 1e-14, 0.0);
  assert_close(rc_engine_vibration_factor(&p, 1400.0), 0.2, 1e-14, 0.0);
  assert_close(rc_engine_vibration_factor(&p, 1900.0), 0.3, 1e-14, 0.0);
  assert_close(rc_engine_vibration_factor(&p, 2250.0), 0.75, 1e-14, 0.0);
  /* Off-centre points: 1200 rpm is a quarter of 1000..1800. */
  assert_close(rc_engine_vibration_factor(&p, 1200.0), 0.25, 1e-14, 0.0);
  assert_close(rc_engine_vibration_factor(&p, 2100.0), 0.6, 1e-14, 0.0);
  for (double n = 0.0; n <= 2500.0; n += 12.5) {
    assert_close(rc_engine_vibration_factor(&p, n), ref_fn(n), 1e-13, 1e-15);
  }
}

static void vibration_factor_is_clamped_outside_the_table(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  assert_true(rc_engine_vibration_factor(&p, -50.0) == 0.0);
  assert_true(rc_engine_vibration_factor(&p, 2500.001) == 1.0);
  assert_true(rc_engine_vibration_factor(&p, 3000.0) == 1.0);
  assert_true(rc_engine_vibration_factor(&p, 1e9) == 1.0);
  /* A table that starts above zero is clamped to its first row. */
  p.vibration_points = 3;
  const double x[] = {500.0, 1500.0, 2000.0};
  const double y[] = {0.2, 0.4, 0.9};
  memcpy(p.vibration_speed_rpm, x, sizeof x);
  memcpy(p.vibration_factor, y, sizeof y);
  assert_true(rc_engine_vibration_factor(&p, 100.0) == 0.2);
  assert_close(rc_engine_vibration_factor(&p, 1000.0), 0.3, 1e-14, 0.0);
  assert_close(rc_engine_vibration_factor(&p, 1750.0), 0.65, 1e-14, 0.0);
  assert_true(rc_engine_vibration_factor(&p, 2200.0) == 0.9);
  /* A one-row table is a constant. */
  p.vibration_points = 1;
  assert_true(rc_engine_vibration_factor(&p, 0.0) == 0.2);
  assert_true(rc_engine_vibration_factor(&p, 5000.0) == 0.2);
}

static void boost_retention_halves_at_critical_leak_area(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  assert_true(rc_engine_boost_retention(&p, 0.0) == 1.0);
  assert_close(rc_engine_boost_retention(&p, A_C), 0.5, 1e-15, 0.0);
  assert_close(rc_engine_boost_retention(&p, 3.0 * A_C), 0.25, 1e-15, 0.0);
  assert_close(rc_engine_boost_retention(&p, A_MAX), 1.0 / 6.0, 1e-15, 0.0);
  for (double a = 0.0; a <= 0.02; a += 0.0005) {
    assert_close(rc_engine_boost_retention(&p, a), ref_g(a), 1e-15, 0.0);
  }
}

static void max_power_falls_from_rated_towards_the_unboosted_share(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  assert_close(rc_engine_max_power_kw(&p, 0.0), 108.0, 1e-15, 0.0);
  assert_close(rc_engine_max_power_kw(&p, A_C), 108.0 * (0.25 + 0.75 * 0.5), 1e-15, 0.0);
  assert_close(rc_engine_max_power_kw(&p, A_MAX), 108.0 * (0.25 + 0.75 / 6.0), 1e-15, 0.0);
  assert_close(rc_engine_max_power_kw(&p, 1e3), 27.0, 1e-5, 0.0); /* f P_rated */
  double previous = INFINITY;
  for (double a = 0.0; a <= 0.02; a += 0.0005) {
    double pmax = rc_engine_max_power_kw(&p, a);
    assert_close(pmax, ref_pmax(a), 1e-15, 0.0);
    assert_true(pmax < previous);
    previous = pmax;
  }
}

static void load_fraction_is_share_over_max_power_saturating_at_one(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  assert_true(rc_engine_load_fraction(&p, 0.0, 0.0) == 0.0);
  assert_close(rc_engine_load_fraction(&p, 0.0, 54.0), 0.5, 1e-15, 0.0);
  assert_close(rc_engine_load_fraction(&p, A_C, 33.75), 0.5, 1e-15, 0.0); /* P_max 67.5 */
  assert_true(rc_engine_load_fraction(&p, 0.0, 108.0) == 1.0);
  assert_true(rc_engine_load_fraction(&p, 0.0, 200.0) == 1.0);
  /* 60 kW fits a clean engine but not one with P_max(0.006) = 47.25 kW. */
  assert_close(rc_engine_load_fraction(&p, 0.0, 60.0), 60.0 / 108.0, 1e-15, 0.0);
  assert_true(rc_engine_load_fraction(&p, 0.006, 60.0) == 1.0);
}

static void leak_rate_follows_the_pressure_and_vibration_terms(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  /* Zero load: p_int = p_amb, N = idle = 1000 rpm, f_N = 0.3. */
  assert_close(rc_engine_leak_rate(&p, 0.0, 0.0, 1.4e-12, 1.2e-8), 0.3 * 1.2e-8, 1e-14, 0.0);
  /* Full load, no leak: u = 1, g = 1, p_int = p_amb + dp, N = 1800, f_N = 0.1. */
  const double p_int = P_AMB + DP_RATED;
  const double full = 1.4e-12 * (p_int * p_int - P_AMB * P_AMB) / P_AMB + 1.2e-8 * 0.1;
  assert_close(rc_engine_leak_rate(&p, 0.0, 108.0, 1.4e-12, 1.2e-8), full, 1e-13, 0.0);
  /* Half load at A = A_c: u = 27 / 67.5 = 0.4, g = 0.5, N = 1320 rpm,
   * f_N = 0.3 - 0.2 * 320 / 800 = 0.22. */
  const double p_half = P_AMB + DP_RATED * 0.4 * 0.5;
  const double half = 2e-12 * (p_half * p_half - P_AMB * P_AMB) / P_AMB + 1e-8 * 0.22;
  assert_close(rc_engine_leak_rate(&p, A_C, 27.0, 2e-12, 1e-8), half, 1e-13, 0.0);
  for (double a = 0.0; a < A_MAX; a += 0.0007) {
    for (double share = 0.0; share <= 120.0; share += 15.0) {
      assert_close(rc_engine_leak_rate(&p, a, share, 1.4e-12, 1.2e-8),
                   ref_rate(a, share, 1.4e-12, 1.2e-8), 1e-12, 0.0);
    }
  }
}

static void leak_rate_is_zero_at_and_above_max_leak_area(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  assert_true(rc_engine_leak_rate(&p, A_MAX, 50.0, 1.4e-12, 1.2e-8) == 0.0);
  assert_true(rc_engine_leak_rate(&p, 0.02, 50.0, 1.4e-12, 1.2e-8) == 0.0);
  assert_true(rc_engine_leak_rate(&p, A_MAX * (1 - 1e-9), 50.0, 1.4e-12, 1.2e-8) > 0.0);
  /* With no growth parameters nothing grows either. */
  assert_true(rc_engine_leak_rate(&p, 0.0, 50.0, 0.0, 0.0) == 0.0);
}

static void vibration_factor_is_zero_for_a_stopped_engine(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  /* Off: N = 0 gives f_N = 0 and no boost, so no growth; the integrator
   * keeps such an engine's leak exactly (integrate tests below). */
  assert_true(rc_engine_vibration_factor(&p, 0.0) == 0.0);
  assert_true(rc_engine_vibration_factor(&p, -1.0) == 0.0);
}

/* --- CVODE integrator --- */

typedef struct {
  double a0, c_p, c_n, share_kw;
  unsigned char running;
} entry_t;

/* Integrate all entries in one call; returns the status. */
static rc_status_t integrate_all(const rc_engine_params_t *p, const entry_t *e, size_t n,
                                 double duration_s, double *out) {
  double c_p[16], c_n[16], share[16];
  unsigned char running[16];
  assert_true(n <= 16);
  for (size_t k = 0; k < n; k++) {
    out[k] = e[k].a0;
    c_p[k] = e[k].c_p;
    c_n[k] = e[k].c_n;
    share[k] = e[k].share_kw;
    running[k] = e[k].running;
  }
  rc_engine_integrator_t *integ = rc_engine_integrator_create(p, 1, n);
  assert_non_null(integ);
  assert_int_equal(rc_engine_integrator_length(integ), n);
  int flag = 12345;
  rc_status_t st = rc_engine_integrate(integ, out, c_p, c_n, share, running, duration_s, &flag);
  if (st == RC_OK) {
    assert_true(flag >= 0);
  }
  rc_engine_integrator_destroy(integ);
  return st;
}

static rc_engine_params_t tight(void) {
  rc_engine_params_t p = defaults();
  p.rel_tol = 1e-10;
  p.abs_tol_m2 = 1e-14;
  return p;
}

static void integrate_zero_load_is_linear_in_time_for_every_entry(void **state) {
  (void)state;
  /* share 0: u = 0, N = 1000 rpm, f_N = 0.3 and p_int = p_amb whatever C_P,
   * so A(t) = A0 + 0.3 C_N t exactly. Different parameters per entry. */
  const entry_t e[] = {
      {0.0, 0.0, 1.2e-8, 0.0, 1},    {0.0, 0.0, 2.0e-8, 0.0, 1},
      {1e-3, 0.0, 0.7e-8, 0.0, 1},   {4e-3, 1.4e-12, 1.0e-8, 0.0, 1},
      {2.5e-3, 9e-12, 5.0e-8, 0.0, 1}, {0.0, 0.0, 0.0, 0.0, 1},
  };
  const size_t n = sizeof e / sizeof e[0];
  const double durations[] = {STEP_S, 1000.0};
  for (int pass = 0; pass < 2; pass++) {
    rc_engine_params_t p = pass == 0 ? tight() : defaults();
    for (size_t d = 0; d < 2; d++) {
      double a[16];
      assert_int_equal(integrate_all(&p, e, n, durations[d], a), RC_OK);
      for (size_t k = 0; k < n; k++) {
        assert_close(a[k], e[k].a0 + 0.3 * e[k].c_n * durations[d], 1e-12, 1e-18);
      }
    }
  }
}

/* Running entries of the nonlinear case, each with its own parameters:
 * light, standard and one-engine loads, load saturating mid-step. */
static const entry_t nonlinear[] = {
    {0.0, 1.4e-12, 1.2e-8, 26.5, 1},    {1e-3, 1.6e-12, 1.5e-8, 26.5, 1},
    {0.0, 1.0e-12, 0.8e-8, 60.0, 1},    {2e-3, 1.2e-12, 1.0e-8, 76.0, 1},
    {5e-3, 1.4e-12, 1.2e-8, 10.0, 1},   {0.0, 1.8e-12, 2.0e-8, 45.0, 1},
    {3e-3, 1.0e-11, 5.0e-8, 300.0, 0}, /* off: must stay exactly 3e-3 */
    {0.0, 0.0, 1.2e-8, 0.0, 1},        /* closed form in the same vector */
};
#define NONLINEAR_COUNT (sizeof nonlinear / sizeof nonlinear[0])

static void integrate_matches_fine_rk4_with_tight_tolerances(void **state) {
  (void)state;
  rc_engine_params_t p = tight();
  double a[16];
  assert_int_equal(integrate_all(&p, nonlinear, NONLINEAR_COUNT, STEP_S, a), RC_OK);
  for (size_t k = 0; k < NONLINEAR_COUNT; k++) {
    const entry_t *e = &nonlinear[k];
    if (!e->running) {
      assert_true(a[k] == e->a0);
      continue;
    }
    const double ref = ref_leak(e->a0, e->share_kw, e->c_p, e->c_n, STEP_S);
    assert_true(ref < 0.95 * A_MAX); /* the cap is tested separately */
    assert_true(ref > e->a0);
    /* Observed errors are below 1e-10; rel_tol is 1e-10. */
    assert_close(a[k], ref, 2e-9, 1e-14);
  }
}

static void integrate_with_default_tolerances_stays_close_to_reference(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  double a[16];
  assert_int_equal(integrate_all(&p, nonlinear, NONLINEAR_COUNT, STEP_S, a), RC_OK);
  for (size_t k = 0; k < NONLINEAR_COUNT; k++) {
    const entry_t *e = &nonlinear[k];
    if (!e->running) {
      assert_true(a[k] == e->a0);
      continue;
    }
    const double ref = ref_leak(e->a0, e->share_kw, e->c_p, e->c_n, STEP_S);
    /* Within 1e-5 of the growth over the step (what CVODE resolves) plus
     * 1e-10 m^2: ample for the default tolerances, tight enough to catch a
     * wrong right-hand side or a step that stops early. */
    assert_close(a[k], ref, 0.0, 1e-5 * (ref - e->a0) + 1e-10);
  }
}

static void integrate_leaves_entries_that_are_off_exactly_unchanged(void **state) {
  (void)state;
  /* Alternate running and off entries; off ones have growth parameters and
   * a load that would make them grow fast if they were integrated. */
  entry_t e[10];
  for (size_t k = 0; k < 10; k++) {
    e[k] = (entry_t){.a0 = 0.0007 * (double)k + 1.234567e-5, .c_p = 1.4e-12 * (1 + 0.1 * k),
                     .c_n = 1.2e-8, .share_kw = 20.0 + 5.0 * (double)k,
                     .running = (unsigned char)(k % 2)};
  }
  rc_engine_params_t p = tight();
  double a[16];
  assert_int_equal(integrate_all(&p, e, 10, STEP_S, a), RC_OK);
  for (size_t k = 0; k < 10; k++) {
    if (e[k].running) {
      assert_close(a[k], ref_leak(e[k].a0, e[k].share_kw, e[k].c_p, e[k].c_n, STEP_S), 2e-9,
                   1e-14);
    } else {
      assert_memory_equal(&a[k], &e[k].a0, sizeof(double));
    }
  }
  /* All off: nothing changes, not even by rounding. */
  for (size_t k = 0; k < 10; k++) {
    e[k].running = 0;
  }
  assert_int_equal(integrate_all(&p, e, 10, STEP_S, a), RC_OK);
  for (size_t k = 0; k < 10; k++) {
    assert_memory_equal(&a[k], &e[k].a0, sizeof(double));
  }
}

static void integrate_caps_leak_area_at_the_maximum(void **state) {
  (void)state;
  const entry_t e[] = {
      {0.0, 4e-11, 1.2e-8, 50.0, 1},  /* reaches A_max within the step */
      {8e-3, 2e-11, 1e-8, 40.0, 1},   /* close to the cap already */
      {A_MAX, 1.4e-12, 1.2e-8, 40.0, 1}, /* at the cap: held */
      {0.02, 1.4e-12, 1.2e-8, 40.0, 1},  /* above it: clamped */
      {0.0, 1.4e-12, 1.2e-8, 26.5, 1},   /* stays below */
      {0.02, 1.4e-12, 1.2e-8, 40.0, 0},  /* off: unchanged even above the cap */
  };
  /* The reference confirms the first two hit the cap well before the end. */
  assert_true(ref_leak(e[0].a0, e[0].share_kw, e[0].c_p, e[0].c_n, 0.5 * STEP_S) == A_MAX);
  assert_true(ref_leak(e[1].a0, e[1].share_kw, e[1].c_p, e[1].c_n, 0.5 * STEP_S) == A_MAX);
  for (int pass = 0; pass < 2; pass++) {
    rc_engine_params_t p = pass == 0 ? tight() : defaults();
    double a[16];
    assert_int_equal(integrate_all(&p, e, 6, STEP_S, a), RC_OK);
    assert_true(a[0] == A_MAX);
    assert_true(a[1] == A_MAX);
    assert_true(a[2] == A_MAX);
    assert_true(a[3] == A_MAX);
    assert_true(a[4] < A_MAX);
    assert_true(a[5] == 0.02);
  }
}

/* The integrator solves the ODE without the hold and clamps the result (the
 * held solution is the free one clamped). Just before the cap is reached the
 * result must still be the held reference, and just after it exactly A_max. */
static void integrate_around_the_moment_the_cap_is_reached(void **state) {
  (void)state;
  /* A load that never saturates (P_max(A_max) = 40.5 kW), so the solution is
   * smooth up to the cap and the reference converges there. */
  const entry_t e = {0.0, 2e-10, 1.2e-8, 26.5, 1};
  assert_true(ref_rk4(e.a0, e.share_kw, e.c_p, e.c_n, 0.5 * STEP_S, 20000) == A_MAX);
  /* Bisect for the time t_cap at which the leak reaches A_max. */
  double lo = 0.0, hi = 0.5 * STEP_S;
  for (int i = 0; i < 30; i++) {
    const double mid = 0.5 * (lo + hi);
    if (ref_rk4(e.a0, e.share_kw, e.c_p, e.c_n, mid, 20000) < A_MAX) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double t_cap = hi;
  rc_engine_params_t p = tight();
  double a[16];
  const double before = 0.98 * t_cap;
  const double ref_before = ref_leak(e.a0, e.share_kw, e.c_p, e.c_n, before);
  assert_true(ref_before > 0.95 * A_MAX && ref_before < A_MAX);
  assert_int_equal(integrate_all(&p, &e, 1, before, a), RC_OK);
  assert_close(a[0], ref_before, 1e-8, 1e-14);
  assert_int_equal(integrate_all(&p, &e, 1, 1.02 * t_cap, a), RC_OK);
  assert_true(a[0] == A_MAX);
}

static void integrate_in_two_halves_equals_one_full_step(void **state) {
  (void)state;
  /* The ODE is autonomous, so two calls of T/2 on one reused integrator
   * must agree with one call of T. */
  rc_engine_params_t p = tight();
  const size_t n = NONLINEAR_COUNT;
  double full[16], half[16], c_p[16], c_n[16], share[16];
  unsigned char running[16];
  for (size_t k = 0; k < n; k++) {
    full[k] = half[k] = nonlinear[k].a0;
    c_p[k] = nonlinear[k].c_p;
    c_n[k] = nonlinear[k].c_n;
    share[k] = nonlinear[k].share_kw;
    running[k] = nonlinear[k].running;
  }
  rc_engine_integrator_t *integ = rc_engine_integrator_create(&p, 1, n);
  assert_non_null(integ);
  assert_int_equal(rc_engine_integrate(integ, full, c_p, c_n, share, running, STEP_S, NULL),
                   RC_OK);
  assert_true(rc_engine_integrator_last_steps(integ) > 0);
  assert_int_equal(rc_engine_integrate(integ, half, c_p, c_n, share, running, STEP_S / 2, NULL),
                   RC_OK);
  assert_int_equal(rc_engine_integrate(integ, half, c_p, c_n, share, running, STEP_S / 2, NULL),
                   RC_OK);
  for (size_t k = 0; k < n; k++) {
    assert_close(half[k], full[k], 1e-8, 1e-14);
  }
  rc_engine_integrator_destroy(integ);
}

static void integrate_result_does_not_depend_on_off_entries_in_the_vector(void **state) {
  (void)state;
  /* Entries of engines that are off must not loosen the error control of
   * the running ones: one running entry alone, and the same entry among
   * 999 entries that are off, give the same result. */
  rc_engine_params_t p = defaults();
  enum { LEN = 1000, AT = 500 };
  static double a[LEN], c_p[LEN], c_n[LEN], share[LEN];
  static unsigned char running[LEN];
  for (size_t k = 0; k < LEN; k++) {
    a[k] = 1e-3;
    c_p[k] = 1.4e-12;
    c_n[k] = 1.2e-8;
    share[k] = 60.0;
    running[k] = k == AT;
  }
  rc_engine_integrator_t *many = rc_engine_integrator_create(&p, 1, LEN);
  rc_engine_integrator_t *one = rc_engine_integrator_create(&p, 1, 1);
  assert_non_null(many);
  assert_non_null(one);
  double alone = 1e-3;
  const unsigned char on = 1;
  assert_int_equal(rc_engine_integrate(one, &alone, c_p, c_n, share, &on, STEP_S, NULL), RC_OK);
  assert_int_equal(rc_engine_integrate(many, a, c_p, c_n, share, running, STEP_S, NULL), RC_OK);
  assert_close(a[AT], alone, 1e-11, 0.0); /* rounding only */
  assert_true(a[AT] > 1e-3);
  for (size_t k = 0; k < LEN; k++) {
    if (k != AT) {
      assert_true(a[k] == 1e-3);
    }
  }
  rc_engine_integrator_destroy(many);
  rc_engine_integrator_destroy(one);
}

/* One entry alone, integrated by its own one-entry integrator. */
static double integrate_alone(const rc_engine_params_t *p, double a0, double c_p, double c_n,
                              double share_kw) {
  rc_engine_integrator_t *one = rc_engine_integrator_create(p, 1, 1);
  assert_non_null(one);
  const unsigned char on = 1;
  double a = a0;
  assert_int_equal(rc_engine_integrate(one, &a, &c_p, &c_n, &share_kw, &on, STEP_S, NULL), RC_OK);
  rc_engine_integrator_destroy(one);
  return a;
}

static void integrate_packs_moving_entries_with_their_own_block_parameters(void **state) {
  (void)state;
  /* The integrator packs the entries that move (running, below A_L,max)
   * into a shorter CVODE vector. Three blocks with different engines and
   * running patterns of 1 to all 120 entries (so vectors of several
   * lengths): every moving entry must match its own one-entry integration
   * with its block's engine (both within the tight tolerances of the true
   * solution), entries that are off or held must not change, and a
   * pattern integrated again after the others must give the same bits. */
  enum { BLOCK = 40, LEN = 3 * BLOCK, PATTERNS = 5 };
  rc_engine_params_t p[3] = {tight(), tight(), tight()};
  p[1].rated_power_kw = 80.0;
  p[2].critical_leak_area_m2 = 0.003;
  p[2].max_leak_area_m2 = 0.008;
  rc_engine_integrator_t *integ = rc_engine_integrator_create(p, 3, BLOCK);
  assert_non_null(integ);
  static double a0[LEN], c_p[LEN], c_n[LEN], share[LEN], first[LEN];
  static unsigned char running[LEN];
  for (size_t k = 0; k < LEN; k++) {
    a0[k] = k % 7 == 0 ? 0.0 : 1e-4 * (double)(k % 13);
    a0[k] = k % 11 == 5 ? p[k / BLOCK].max_leak_area_m2 : a0[k]; /* held */
    c_p[k] = 1.0e-12 * (1.0 + 0.01 * (double)(k % 17));
    c_n[k] = 1.0e-8 * (1.0 + 0.02 * (double)(k % 5));
    share[k] = 20.0 + (double)(k % 9) * 8.0;
  }
  for (int pass = 0; pass <= PATTERNS; pass++) {
    const int pattern = pass % PATTERNS; /* the last pass repeats pattern 0 */
    double a[LEN];
    size_t moving = 0;
    for (size_t k = 0; k < LEN; k++) {
      running[k] = pattern == 0   ? k % 3 == 1
                   : pattern == 1 ? 1
                   : pattern == 2 ? k == 77
                   : pattern == 3 ? k >= 2 * BLOCK
                                  : k < BLOCK || k % 2 == 0;
      a[k] = a0[k];
      moving += running[k] && a0[k] < p[k / BLOCK].max_leak_area_m2;
    }
    assert_true(moving >= 1);
    assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, STEP_S, NULL), RC_OK);
    for (size_t k = 0; k < LEN; k++) {
      const rc_engine_params_t *e = &p[k / BLOCK];
      if (!running[k] || a0[k] >= e->max_leak_area_m2) {
        assert_true(a[k] == a0[k]);
        continue;
      }
      const double alone = integrate_alone(e, a0[k], c_p[k], c_n[k], share[k]);
      assert_true(alone > a0[k]);
      /* Observed within 1.1e-8 (loads that saturate mid-step); another
       * block's engine would be off by percents. */
      assert_close(a[k], alone, 1e-7, 1e-14);
    }
    if (pass == 0) {
      memcpy(first, a, sizeof a);
    } else if (pass == PATTERNS) {
      assert_memory_equal(a, first, sizeof a);
    }
  }
  rc_engine_integrator_destroy(integ);
}

/* An engine whose table has rows inside its speed range, with the low end
 * between two rows and a row at the high end: the integrator reads the table
 * as pieces over that range (engine.c), which Table 3 alone (one piece) would
 * not exercise. Leak rates and whole steps against the page's interpolation. */
static const double PIECES_X[] = {0.0, 900.0, 1200.0, 1500.0, 1700.0, 1900.0, 2500.0};
static const double PIECES_Y[] = {0.0, 0.2, 0.6, 0.1, 0.4, 0.9, 1.0};
static const ref_table_t PIECES = {PIECES_X, PIECES_Y, 7, 1050.0, 850.0};

static rc_engine_params_t pieces_engine(void) {
  rc_engine_params_t p = tight();
  p.vibration_points = 7;
  memcpy(p.vibration_speed_rpm, PIECES_X, sizeof PIECES_X);
  memcpy(p.vibration_factor, PIECES_Y, sizeof PIECES_Y);
  p.idle_speed_rpm = PIECES.idle_rpm;
  p.speed_range_rpm = PIECES.range_rpm;
  return p;
}

static void integrate_reads_a_table_with_rows_inside_the_speed_range(void **state) {
  (void)state;
  const rc_engine_params_t p = pieces_engine();
  for (double a = 0.0; a < A_MAX; a += 0.0007) {
    for (double share = 0.0; share <= 120.0; share += 5.0) {
      assert_close(rc_engine_leak_rate(&p, a, share, 1.4e-12, 1.2e-8),
                   ref_rate_on(&PIECES, a, share, 1.4e-12, 1.2e-8), 1e-12, 0.0);
    }
  }
  /* Loads from idle to saturated; with C_P = 0 the growth is the vibration
   * term alone, so a wrong piece shows in full. */
  enum { N = 12 };
  double a[N], c_p[N], c_n[N], share[N];
  unsigned char running[N];
  for (size_t k = 0; k < N; k++) {
    a[k] = 1e-4 * (double)(k % 4);
    c_p[k] = k % 2 ? 1.4e-12 : 0.0;
    c_n[k] = 1.2e-8;
    share[k] = 10.0 * (double)k; /* 0 to 110 kW: u from 0 to saturated */
    running[k] = 1;
  }
  double a0[N];
  memcpy(a0, a, sizeof a);
  rc_engine_integrator_t *integ = rc_engine_integrator_create(&p, 1, N);
  assert_non_null(integ);
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, STEP_S, NULL), RC_OK);
  for (size_t k = 0; k < N; k++) {
    /* The table's kinks, crossed mid-step as the leak grows, keep RK4 from
     * converging to ref_leak's 1e-13, so a fixed fine step. Observed within
     * 7e-9 (CVODE steps across the kinks); a wrong piece of the table would
     * be off by percents. */
    const double ref = ref_rk4_on(&PIECES, a0[k], share[k], c_p[k], c_n[k], STEP_S, 1L << 18);
    print_message("share %5.1f: %.15e against %.15e\n", share[k], a[k], ref);
    assert_true(ref > a0[k]);
    assert_close(a[k], ref, 1e-7, 1e-14);
  }
  rc_engine_integrator_destroy(integ);
}

static void integrate_zero_duration_changes_nothing(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  double a[16];
  assert_int_equal(integrate_all(&p, nonlinear, NONLINEAR_COUNT, 0.0, a), RC_OK);
  for (size_t k = 0; k < NONLINEAR_COUNT; k++) {
    assert_true(a[k] == nonlinear[k].a0);
  }
}

static void integrate_rejects_bad_arguments_and_leaves_input(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  rc_engine_integrator_t *integ = rc_engine_integrator_create(&p, 1, 2);
  assert_non_null(integ);
  double a[2] = {1e-3, 2e-3};
  const double c_p[2] = {1.4e-12, 1.4e-12}, c_n[2] = {1.2e-8, 1.2e-8}, share[2] = {30, 30};
  const unsigned char running[2] = {1, 1};
  assert_int_equal(rc_engine_integrate(NULL, a, c_p, c_n, share, running, 10.0, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate(integ, NULL, c_p, c_n, share, running, 10.0, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate(integ, a, NULL, c_n, share, running, 10.0, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate(integ, a, c_p, NULL, share, running, 10.0, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, NULL, running, 10.0, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, NULL, 10.0, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, -1.0, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, NAN, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, INFINITY, NULL),
                   RC_E_INVALID_ARG);
  assert_true(a[0] == 1e-3 && a[1] == 2e-3);
  rc_engine_integrator_destroy(integ);
}

static void integrate_solver_failure_reports_flag_and_leaves_input(void **state) {
  (void)state;
  /* Tolerances far below double precision: CVODE refuses (CV_TOO_MUCH_ACC
   * or similar), which must come back as RC_E_SOLVER with the input intact. */
  rc_engine_params_t p = defaults();
  p.rel_tol = 1e-300;
  p.abs_tol_m2 = 1e-300;
  rc_engine_integrator_t *integ = rc_engine_integrator_create(&p, 1, 2);
  assert_non_null(integ);
  double a[2] = {1e-3, 2e-3};
  const double c_p[2] = {1.4e-12, 1.4e-12}, c_n[2] = {1.2e-8, 1.2e-8}, share[2] = {30, 30};
  const unsigned char running[2] = {1, 1};
  int flag = 0;
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, STEP_S, &flag),
                   RC_E_SOLVER);
  assert_true(flag < 0);
  assert_true(a[0] == 1e-3 && a[1] == 2e-3);
  rc_engine_integrator_destroy(integ);
}

/* --- Fixed-step RK4 alternative --- */

static void integrate_rk4_converges_to_the_reference(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  const size_t n = NONLINEAR_COUNT;
  double c_p[16], c_n[16], share[16];
  unsigned char running[16];
  for (size_t k = 0; k < n; k++) {
    c_p[k] = nonlinear[k].c_p;
    c_n[k] = nonlinear[k].c_n;
    share[k] = nonlinear[k].share_kw;
    running[k] = nonlinear[k].running;
  }
  /* Fourth order: 8 steps of 26 minutes are already close, 1024 match. */
  const unsigned substeps[] = {8, 1024};
  const double bound[] = {1e-5, 1e-9};
  for (int s = 0; s < 2; s++) {
    double a[16];
    for (size_t k = 0; k < n; k++) {
      a[k] = nonlinear[k].a0;
    }
    assert_int_equal(rc_engine_integrate_rk4(&p, 1, a, c_p, c_n, share, running, n, STEP_S,
                                             substeps[s]),
                     RC_OK);
    for (size_t k = 0; k < n; k++) {
      const entry_t *e = &nonlinear[k];
      if (!e->running) {
        assert_memory_equal(&a[k], &e->a0, sizeof(double));
        continue;
      }
      const double ref = ref_leak(e->a0, e->share_kw, e->c_p, e->c_n, STEP_S);
      assert_close(a[k], ref, 0.0, bound[s] * (ref - e->a0) + 1e-15);
    }
  }
}

static void integrate_rk4_caps_and_rejects_bad_arguments(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  double a[3] = {0.0, 0.02, 0.02};
  const double c_p[3] = {4e-11, 1.4e-12, 1.4e-12}, c_n[3] = {1.2e-8, 1.2e-8, 1.2e-8};
  const double share[3] = {50.0, 40.0, 40.0};
  const unsigned char running[3] = {1, 1, 0};
  assert_int_equal(rc_engine_integrate_rk4(&p, 1, a, c_p, c_n, share, running, 3, STEP_S, 64),
                   RC_OK);
  assert_true(a[0] == A_MAX); /* reached within the step */
  assert_true(a[1] == A_MAX); /* clamped */
  assert_true(a[2] == 0.02);  /* off: unchanged */
  assert_int_equal(rc_engine_integrate_rk4(&p, 1, a, c_p, c_n, share, running, 3, STEP_S, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate_rk4(&p, 1, a, c_p, c_n, share, running, 3, -1.0, 8),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate_rk4(&p, 1, a, c_p, c_n, share, running, 3, NAN, 8),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate_rk4(NULL, 1, a, c_p, c_n, share, running, 3, STEP_S, 8),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_engine_integrate_rk4(&p, 1, NULL, c_p, c_n, share, running, 3, STEP_S, 8),
                   RC_E_INVALID_ARG);
}

static void integrator_create_rejects_zero_length_and_null_params(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  assert_null(rc_engine_integrator_create(&p, 1, 0));
  assert_null(rc_engine_integrator_create(NULL, 1, 4));
  rc_engine_integrator_destroy(NULL); /* accepted */
  rc_engine_integrator_t *integ = rc_engine_integrator_create(&p, 1, 200);
  assert_non_null(integ);
  assert_int_equal(rc_engine_integrator_length(integ), 200);
  rc_engine_integrator_destroy(integ);
}

/* More blocks than an integrator holds, a length no buffer could hold, and
 * every argument of the RK4 integration refused; a zero duration changes
 * no leak. */
static void integrator_and_rk4_refuse_impossible_requests(void **state) {
  (void)state;
  rc_engine_params_t p = defaults();
  assert_null(rc_engine_integrator_create(&p, 0, 4));
  assert_null(rc_engine_integrator_create(&p, RC_ENGINE_MAX_BLOCKS + 1, 4));
  assert_null(rc_engine_integrator_create(&p, 1, SIZE_MAX / 2));
  double leak[2] = {1e-4, 2e-4}, c_p[2] = {1.4e-12, 1.4e-12}, c_n[2] = {1.2e-8, 1.2e-8};
  double share[2] = {50.0, 50.0};
  unsigned char running[2] = {1, 1};
  const double before[2] = {leak[0], leak[1]};
  for (int missing = 0; missing < 10; missing++) {
    const rc_engine_params_t *pp = missing == 0 ? NULL : &p;
    double *l = missing == 1 ? NULL : leak;
    const double *a = missing == 2 ? NULL : c_p, *b = missing == 3 ? NULL : c_n;
    const double *s = missing == 4 ? NULL : share;
    const unsigned char *r = missing == 5 ? NULL : running;
    const unsigned substeps = missing == 6 ? 0 : 4;
    const size_t blocks = missing == 7 ? 0 : 1;
    const double duration = missing == 8 ? -1.0 : missing == 9 ? INFINITY : 3600.0;
    assert_int_equal(rc_engine_integrate_rk4(pp, blocks, l, a, b, s, r, 2, duration, substeps),
                     RC_E_INVALID_ARG);
  }
  assert_memory_equal(leak, before, sizeof leak);
  assert_int_equal(rc_engine_integrate_rk4(&p, 1, leak, c_p, c_n, share, running, 2, 0.0, 4),
                   RC_OK);
  assert_memory_equal(leak, before, sizeof leak);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(default_params_are_the_reference_values),
      cmocka_unit_test(vibration_factor_is_exact_at_table_3_points),
      cmocka_unit_test(vibration_factor_interpolates_linearly_between_points),
      cmocka_unit_test(vibration_factor_is_clamped_outside_the_table),
      cmocka_unit_test(boost_retention_halves_at_critical_leak_area),
      cmocka_unit_test(max_power_falls_from_rated_towards_the_unboosted_share),
      cmocka_unit_test(load_fraction_is_share_over_max_power_saturating_at_one),
      cmocka_unit_test(leak_rate_follows_the_pressure_and_vibration_terms),
      cmocka_unit_test(leak_rate_is_zero_at_and_above_max_leak_area),
      cmocka_unit_test(vibration_factor_is_zero_for_a_stopped_engine),
      cmocka_unit_test(integrate_zero_load_is_linear_in_time_for_every_entry),
      cmocka_unit_test(integrate_matches_fine_rk4_with_tight_tolerances),
      cmocka_unit_test(integrate_with_default_tolerances_stays_close_to_reference),
      cmocka_unit_test(integrate_leaves_entries_that_are_off_exactly_unchanged),
      cmocka_unit_test(integrate_caps_leak_area_at_the_maximum),
      cmocka_unit_test(integrate_around_the_moment_the_cap_is_reached),
      cmocka_unit_test(integrate_in_two_halves_equals_one_full_step),
      cmocka_unit_test(integrate_result_does_not_depend_on_off_entries_in_the_vector),
      cmocka_unit_test(integrate_reads_a_table_with_rows_inside_the_speed_range),
      cmocka_unit_test(integrate_zero_duration_changes_nothing),
      cmocka_unit_test(integrate_rejects_bad_arguments_and_leaves_input),
      cmocka_unit_test(integrate_solver_failure_reports_flag_and_leaves_input),
      cmocka_unit_test(integrate_rk4_converges_to_the_reference),
      cmocka_unit_test(integrate_rk4_caps_and_rejects_bad_arguments),
      cmocka_unit_test(integrator_create_rejects_zero_length_and_null_params),
      cmocka_unit_test(integrate_packs_moving_entries_with_their_own_block_parameters),
      cmocka_unit_test(integrator_and_rk4_refuse_impossible_requests),
  };
  int failed = 0;
  static const rc_leak_integrator_t integrators[] = {RC_LEAK_INTEGRATOR_CVODE,
                                                     RC_LEAK_INTEGRATOR_DP54};
  for (size_t k = 0; k < sizeof integrators / sizeof integrators[0]; k++) {
    integrator_under_test = integrators[k];
    print_message("leak integrator %s\n", k == 0 ? "CVODE" : "DP54");
    failed += cmocka_run_group_tests(tests, NULL, NULL);
  }
  return failed;
}
