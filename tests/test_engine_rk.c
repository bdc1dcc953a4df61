/* The Dormand-Prince 5(4) integrator of the leak ODE (engine_rk.h, chosen
 * by rc_engine_params_t.integrator = RC_LEAK_INTEGRATOR_DP54), against CVODE
 * at tight tolerances as the reference: loads from idle to beyond the
 * rating, saturation reached mid-step, entries held at A_L,max, the
 * running mask, several blocks of different engines, and its failures. */
#include "unit.h"

#include <string.h>

#include "engine_rk.h"
#include "reconf/engine.h"

#define STEP_S (3.5 * 3600.0)
#define MAX_N 512

static rc_engine_params_t engine(rc_leak_integrator_t integrator, double rel, double abs_m2) {
  rc_engine_params_t p;
  rc_engine_params_default(&p);
  p.integrator = integrator;
  p.rel_tol = rel;
  p.abs_tol_m2 = abs_m2;
  return p;
}

/* One step of `n` entries per block (blocks of `n / blocks`), by the
 * integrator each params[b].integrator names (params[0]'s tolerances). */
static void step_all(const rc_engine_params_t *params, size_t blocks, size_t n, double *a,
                     const double *c_p, const double *c_n, const double *share,
                     const unsigned char *running) {
  rc_engine_integrator_t *integ = rc_engine_integrator_create(params, blocks, n / blocks);
  assert_non_null(integ);
  int flag = 1;
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, STEP_S, &flag), RC_OK);
  assert_int_equal(flag, 0);
  rc_engine_integrator_destroy(integ);
}

/* The same entries with params' engines (integrator and tolerances
 * replaced) by CVODE at rel 1e-10 / abs 1e-14, and by DP54 at `rel`/`abs`;
 * returns the largest difference. */
static double worst_against_cvode(const rc_engine_params_t *params, size_t blocks, size_t n,
                                  const double *a0, const double *c_p, const double *c_n,
                                  const double *share, const unsigned char *running, double rel,
                                  double abs_m2, double *out) {
  assert_true(n <= MAX_N && blocks <= RC_ENGINE_MAX_BLOCKS);
  rc_engine_params_t ref[RC_ENGINE_MAX_BLOCKS], dp[RC_ENGINE_MAX_BLOCKS];
  for (size_t b = 0; b < blocks; b++) {
    ref[b] = dp[b] = params[b];
    ref[b].integrator = RC_LEAK_INTEGRATOR_CVODE;
    ref[b].rel_tol = 1e-10;
    ref[b].abs_tol_m2 = 1e-14;
    dp[b].integrator = RC_LEAK_INTEGRATOR_DP54;
    dp[b].rel_tol = rel;
    dp[b].abs_tol_m2 = abs_m2;
  }
  static double exact[MAX_N];
  memcpy(exact, a0, n * sizeof(double));
  memcpy(out, a0, n * sizeof(double));
  step_all(ref, blocks, n, exact, c_p, c_n, share, running);
  step_all(dp, blocks, n, out, c_p, c_n, share, running);
  double worst = 0.0;
  for (size_t k = 0; k < n; k++) {
    const double e = fabs(out[k] - exact[k]);
    worst = e > worst ? e : worst;
  }
  return worst;
}

/* The load where a default engine with leak `a` saturates: P_max(a). */
static double saturating_share(double a) {
  rc_engine_params_t p;
  rc_engine_params_default(&p);
  return rc_engine_max_power_kw(&p, a);
}

/* A grid of starting leaks (0 to 0.9 A_L,max) and loads (idle to 1.3
 * times the rating) with the priors' C_P and C_N around their means. */
static size_t grid(double *a0, double *c_p, double *c_n, double *share, unsigned char *running) {
  size_t n = 0;
  for (int i = 0; i < 10; i++) {
    for (int l = 0; l <= 26; l++, n++) {
      a0[n] = 0.0009 * i;
      share[n] = 108.0 * 0.05 * l;
      c_p[n] = 1.4e-12 * (0.8 + 0.04 * (double)(n % 11));
      c_n[n] = 1.2e-8 * (0.7 + 0.1 * (double)(n % 7));
      running[n] = 1;
    }
  }
  return n;
}

static void tight_dp54_agrees_with_tight_cvode_over_loads_and_leaks(void **state) {
  (void)state;
  static double a0[MAX_N], c_p[MAX_N], c_n[MAX_N], share[MAX_N], a[MAX_N];
  static unsigned char running[MAX_N];
  const size_t n = grid(a0, c_p, c_n, share, running);
  const rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, 1e-10, 1e-14);
  const double worst = worst_against_cvode(&p, 1, n, a0, c_p, c_n, share, running, 1e-10, 1e-14, a);
  print_message("tight DP54 against tight CVODE: %.3e m^2\n", worst);
  /* Observed 7e-11 (mostly the reference's own error); a wrong Butcher
   * coefficient is off by 1e-7 or more. */
  assert_true(worst <= 5e-10);
  size_t grew = 0;
  for (size_t k = 0; k < n; k++) {
    grew += a[k] > a0[k];
  }
  assert_true(grew == n); /* every entry has a positive rate */
}

/* The grid's entries run by three integrators side by side, each from its
 * own states: CVODE at rel 1e-10 / abs 1e-14 (the reference), and DP54 and
 * CVODE at the defaults' tolerances, with the defaults' worst errors
 * against the reference so far. */
typedef struct {
  double exact[MAX_N], dp[MAX_N], cv[MAX_N];
  double dp_worst, cv_worst;
} side_by_side_t;

static void side_by_side_start(side_by_side_t *r, const double *a0, size_t n) {
  memcpy(r->exact, a0, n * sizeof(double));
  memcpy(r->dp, a0, n * sizeof(double));
  memcpy(r->cv, a0, n * sizeof(double));
  r->dp_worst = r->cv_worst = 0.0;
}

/* One step of all three, then the worst errors updated. */
static void side_by_side_step(side_by_side_t *r, size_t n, const double *c_p, const double *c_n,
                              const double *share, const unsigned char *running) {
  const rc_engine_params_t ref = engine(RC_LEAK_INTEGRATOR_CVODE, 1e-10, 1e-14);
  const rc_engine_params_t dp54 = engine(RC_LEAK_INTEGRATOR_DP54, 1e-6, 1e-10);
  const rc_engine_params_t cvode = engine(RC_LEAK_INTEGRATOR_CVODE, 1e-6, 1e-10);
  step_all(&ref, 1, n, r->exact, c_p, c_n, share, running);
  step_all(&dp54, 1, n, r->dp, c_p, c_n, share, running);
  step_all(&cvode, 1, n, r->cv, c_p, c_n, share, running);
  for (size_t k = 0; k < n; k++) {
    r->dp_worst = fmax(r->dp_worst, fabs(r->dp[k] - r->exact[k]));
    r->cv_worst = fmax(r->cv_worst, fabs(r->cv[k] - r->exact[k]));
  }
}

static void default_dp54_is_no_less_accurate_than_default_cvode(void **state) {
  (void)state;
  static double a0[MAX_N], c_p[MAX_N], c_n[MAX_N], share[MAX_N];
  static unsigned char running[MAX_N];
  static side_by_side_t r;
  const size_t n = grid(a0, c_p, c_n, share, running);
  side_by_side_start(&r, a0, n);
  side_by_side_step(&r, n, c_p, c_n, share, running);
  const double dp_worst = r.dp_worst, cv_worst = r.cv_worst;
  print_message("defaults: DP54 %.3e, CVODE %.3e m^2\n", dp_worst, cv_worst);
  /* Observed DP54 1.4e-8, CVODE 1.1e-7. */
  assert_true(dp_worst <= cv_worst);
  assert_true(dp_worst <= 5e-8);
}

static void saturation_reached_mid_step_is_landed_on(void **state) {
  (void)state;
  /* Loads just below P_max(A0), so the load saturates as the leak grows
   * within the step: the rate's slope jumps there. Without landing on the
   * kink, the pair's error estimate misses the error of the step across it
   * (observed 1e-7 at the default tolerances); with it, 1e-8. */
  enum { N = 40 };
  double a0[N], c_p[N], c_n[N], share[N], a[N];
  unsigned char running[N];
  for (size_t k = 0; k < N; k++) {
    a0[k] = 0.0002 * (double)(k % 20);
    /* Saturates where P_max falls to the share: 1 to 25 % below. */
    share[k] = saturating_share(a0[k]) * (0.75 + 0.24 * (double)(k % 7) / 6.0);
    c_p[k] = 1.4e-12 * (k < N / 2 ? 1.0 : 1.3);
    c_n[k] = 1.2e-8;
    running[k] = 1;
  }
  const rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, 1e-6, 1e-10);
  const double worst = worst_against_cvode(&p, 1, N, a0, c_p, c_n, share, running, 1e-6, 1e-10, a);
  size_t crossed = 0;
  for (size_t k = 0; k < N; k++) {
    crossed += share[k] > saturating_share(a[k]) && a[k] < p.max_leak_area_m2;
  }
  print_message("saturating mid-step: %zu of %d crossed, worst %.3e m^2\n", crossed, N, worst);
  assert_true(crossed >= N / 2);
  assert_true(worst <= 3e-8);
}

static void single_engine_high_loads_agree(void **state) {
  (void)state;
  /* One engine carrying the whole demand: from 0.9 to 2 times its rating
   * (saturated from the start above P_max(A0)), from new to nearly A_L,max. */
  enum { N = 60 };
  double a0[N], c_p[N], c_n[N], share[N], a[N];
  unsigned char running[N];
  for (size_t k = 0; k < N; k++) {
    a0[k] = 0.00099 * (double)(k % 10);
    share[k] = 108.0 * (0.9 + 0.22 * (double)(k / 10));
    c_p[k] = 1.6e-12;
    c_n[k] = 1.4e-8;
    running[k] = 1;
  }
  const rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, 1e-10, 1e-14);
  const double worst = worst_against_cvode(&p, 1, N, a0, c_p, c_n, share, running, 1e-10, 1e-14, a);
  print_message("high loads: worst %.3e m^2\n", worst);
  assert_true(worst <= 1e-10);
}

static void entries_are_held_at_max_leak_area(void **state) {
  (void)state;
  /* Leaks that reach A_L,max within the step end there exactly; leaks at or
   * above it (running) are held at it; none goes below where it started. */
  enum { N = 12 };
  const rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, 1e-6, 1e-10);
  const double cap = p.max_leak_area_m2;
  double a[N], c_p[N], c_n[N], share[N], a0[N];
  unsigned char running[N];
  for (size_t k = 0; k < N; k++) {
    a0[k] = k < 6 ? cap * (0.8 + 0.03 * (double)k) : cap * (k < 9 ? 1.0 : 1.5);
    share[k] = 150.0; /* saturated: the fastest growth */
    c_p[k] = 4e-12;
    c_n[k] = 1.2e-8;
    running[k] = 1;
  }
  memcpy(a, a0, sizeof a);
  step_all(&p, 1, N, a, c_p, c_n, share, running);
  for (size_t k = 0; k < N; k++) {
    assert_true(a[k] == cap);
  }
}

static void entries_that_are_off_stay_exactly_unchanged(void **state) {
  (void)state;
  enum { N = 24 };
  const rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, 1e-6, 1e-10);
  double a[N], c_p[N], c_n[N], share[N], a0[N], alone[N];
  unsigned char running[N], all[N];
  for (size_t k = 0; k < N; k++) {
    a0[k] = k % 5 == 4 ? 0.02 : 0.0003 * (double)k; /* 0.02: above A_L,max, off */
    share[k] = 10.0 + 5.0 * (double)k;
    c_p[k] = 1.4e-12;
    c_n[k] = 1.2e-8;
    running[k] = k % 2 == 0 ? 1 : 0;
    all[k] = 1;
  }
  running[4] = 0;
  memcpy(a, a0, sizeof a);
  step_all(&p, 1, N, a, c_p, c_n, share, running);
  memcpy(alone, a0, sizeof a);
  step_all(&p, 1, N, alone, c_p, c_n, share, all);
  for (size_t k = 0; k < N; k++) {
    if (running[k]) {
      /* Each entry its own steps: the others running or not changes no bit. */
      assert_true(a[k] == alone[k]);
      assert_true(a0[k] < p.max_leak_area_m2 ? a[k] > a0[k] : a[k] == p.max_leak_area_m2);
    } else {
      assert_true(a[k] == a0[k]);
    }
  }
}

static void blocks_use_their_own_engines_and_match_alone(void **state) {
  (void)state;
  /* Three engines of different ratings, leak scales and tables in one
   * integrator: each entry agrees with tight CVODE over the same blocks, and
   * is bit for bit the entry integrated in a one-block integrator of its
   * engine (no entry's steps depend on another's). */
  enum { BLOCK = 30, N = 3 * BLOCK };
  rc_engine_params_t p[3];
  for (size_t b = 0; b < 3; b++) {
    p[b] = engine(RC_LEAK_INTEGRATOR_DP54, 1e-10, 1e-14);
  }
  p[1].rated_power_kw = 60.0;
  p[2].critical_leak_area_m2 = 0.003;
  p[2].max_leak_area_m2 = 0.008;
  p[2].idle_speed_rpm = 900.0; /* the speed range now crosses Table 3 rows */
  p[2].speed_range_rpm = 1200.0;
  double a0[N], c_p[N], c_n[N], share[N], a[N];
  unsigned char running[N];
  for (size_t k = 0; k < N; k++) {
    a0[k] = 0.0004 * (double)(k % 15);
    share[k] = p[k / BLOCK].rated_power_kw * 0.04 * (double)(k % BLOCK);
    c_p[k] = 1.4e-12;
    c_n[k] = 1.2e-8 * (1.0 + (double)(k % 3));
    running[k] = k % 7 != 3;
  }
  const double worst = worst_against_cvode(p, 3, N, a0, c_p, c_n, share, running, 1e-10, 1e-14, a);
  print_message("three blocks: worst %.3e m^2\n", worst);
  assert_true(worst <= 1e-10);
  for (size_t b = 0; b < 3; b++) {
    double one[BLOCK];
    memcpy(one, a0 + b * BLOCK, sizeof one);
    step_all(&p[b], 1, BLOCK, one, c_p + b * BLOCK, c_n + b * BLOCK, share + b * BLOCK,
             running + b * BLOCK);
    assert_memory_equal(one, a + b * BLOCK, sizeof one);
  }
  /* The wrong block's engine would differ: block 1 against block 0's. */
  double other[BLOCK];
  memcpy(other, a0 + BLOCK, sizeof other);
  step_all(&p[0], 1, BLOCK, other, c_p + BLOCK, c_n + BLOCK, share + BLOCK, running + BLOCK);
  assert_true(memcmp(other, a + BLOCK, sizeof other) != 0);
}

static void failure_reports_and_leaves_input(void **state) {
  (void)state;
  /* A NaN rate never passes the error test: RC_E_SOLVER, flag -1, input
   * unchanged (also the entry that alone would have finished). */
  const rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, 1e-6, 1e-10);
  rc_engine_integrator_t *integ = rc_engine_integrator_create(&p, 1, 2);
  assert_non_null(integ);
  double a[2] = {1e-3, 2e-3};
  const double c_p[2] = {1.4e-12, NAN}, c_n[2] = {1.2e-8, 1.2e-8}, share[2] = {30, 30};
  const unsigned char running[2] = {1, 1};
  int flag = 0;
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, STEP_S, &flag),
                   RC_E_SOLVER);
  assert_int_equal(flag, -1);
  assert_true(a[0] == 1e-3 && a[1] == 2e-3);
  /* No moving entry, or no time: nothing to do, and nothing changes. */
  const unsigned char off[2] = {0, 0};
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, off, STEP_S, &flag), RC_OK);
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, 0.0, &flag), RC_OK);
  assert_true(a[0] == 1e-3 && a[1] == 2e-3);
  assert_int_equal(rc_engine_integrator_last_steps(integ), 0);
  rc_engine_integrator_destroy(integ);
}

static void create_refuses_unknown_integrators(void **state) {
  (void)state;
  rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, 1e-6, 1e-10);
  p.integrator = (rc_leak_integrator_t)RC_LEAK_INTEGRATORS;
  assert_null(rc_engine_integrator_create(&p, 1, 4));
  assert_null(leak_rk_create(4, RC_LEAK_INTEGRATOR_CVODE));
  assert_null(leak_rk_create(0, RC_LEAK_INTEGRATOR_DP54));
  leak_rk_t *rk = leak_rk_create(4, RC_LEAK_INTEGRATOR_DP54);
  assert_non_null(rk);
  leak_rk_destroy(rk);
  leak_rk_destroy(NULL);
}

static void steps_grow_with_the_accuracy_asked(void **state) {
  (void)state;
  /* Rounds (passes of all stages) taken: more for tighter tolerances, and
   * far fewer than CVODE's steps on the same entries at the same ones. */
  static double a0[MAX_N], c_p[MAX_N], c_n[MAX_N], share[MAX_N], a[MAX_N];
  static unsigned char running[MAX_N];
  const size_t n = grid(a0, c_p, c_n, share, running);
  long rounds[3];
  const double rel[3] = {1e-4, 1e-6, 1e-9};
  for (int i = 0; i < 3; i++) {
    const rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, rel[i], rel[i] * 1e-4);
    rc_engine_integrator_t *integ = rc_engine_integrator_create(&p, 1, n);
    memcpy(a, a0, n * sizeof(double));
    assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, STEP_S, NULL),
                     RC_OK);
    rounds[i] = rc_engine_integrator_last_steps(integ);
    rc_engine_integrator_destroy(integ);
  }
  print_message("rounds: %ld, %ld, %ld\n", rounds[0], rounds[1], rounds[2]);
  assert_true(rounds[0] >= 1 && rounds[0] < rounds[1] && rounds[1] < rounds[2]);
}

/* The leak of one entry alone after one step at `p`, and the rounds it took
 * (an entry alone: its own steps, accepted and rejected). */
static double step_alone(const rc_engine_params_t *p, double a0, double c_p, double c_n,
                         double share, long *steps) {
  rc_engine_integrator_t *integ = rc_engine_integrator_create(p, 1, 1);
  assert_non_null(integ);
  const unsigned char on = 1;
  double a = a0;
  assert_int_equal(rc_engine_integrate(integ, &a, &c_p, &c_n, &share, &on, STEP_S, NULL), RC_OK);
  *steps = rc_engine_integrator_last_steps(integ);
  rc_engine_integrator_destroy(integ);
  return a;
}

static void whole_missions_at_the_defaults_beat_cvode_at_the_defaults(void **state) {
  (void)state;
  /* 16 steps of the grid's entries, the load changing from step to step
   * (0.4 to 1.2 times the grid's), each integrator free running so that its
   * errors compound as in a rollout, against CVODE at rel 1e-10 / abs
   * 1e-14 free running too. */
  static double a0[MAX_N], c_p[MAX_N], c_n[MAX_N], base[MAX_N], share[MAX_N];
  static unsigned char running[MAX_N];
  static side_by_side_t r;
  const size_t n = grid(a0, c_p, c_n, base, running);
  side_by_side_start(&r, a0, n);
  for (int t = 0; t < 16; t++) {
    for (size_t k = 0; k < n; k++) {
      share[k] = base[k] * (0.4 + 0.2 * (double)((t + (int)k) % 5));
    }
    side_by_side_step(&r, n, c_p, c_n, share, running);
  }
  const double dp_worst = r.dp_worst, cv_worst = r.cv_worst;
  print_message("whole missions: DP54 %.3e, CVODE %.3e m^2\n", dp_worst, cv_worst);
  /* The bound docs/performance.md states for the defaults: 5e-8 m^2 over a
   * mission (0.0005% of A_L,max); CVODE's error is larger. */
  assert_true(dp_worst <= cv_worst);
  assert_true(dp_worst <= 5e-8);
}

static void a_slowly_moving_entry_takes_one_whole_step(void **state) {
  (void)state;
  /* Two engines sharing a moderate load move their leak by a few percent of
   * A_c in a step: the first step is the whole step and it passes, and the
   * result is within the tolerance of tight CVODE's. A stiffer first-step
   * rule would take two or more. */
  const rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, 1e-6, 1e-10);
  const rc_engine_params_t tight = engine(RC_LEAK_INTEGRATOR_DP54, 1e-10, 1e-14);
  for (int i = 0; i < 3; i++) { /* below P_max(a0) all along: no kink */
    const double a0 = 0.001 * i, share = 30.0 + 10.0 * i;
    long steps, tight_steps;
    const double a = step_alone(&p, a0, 1.4e-12, 1.2e-8, share, &steps);
    const double exact = step_alone(&tight, a0, 1.4e-12, 1.2e-8, share, &tight_steps);
    print_message("a0 %g share %g: %ld steps (tight %ld), moved %.3e\n", a0, share, steps,
                  tight_steps, a - a0);
    assert_int_equal(steps, 1);
    assert_true(tight_steps > 1); /* the step is long enough to need several there */
    assert_true(a > a0 && fabs(a - exact) <= 1e-10 + 1e-6 * a);
  }
}

static void an_entry_with_a_zero_rate_stays_exactly(void **state) {
  (void)state;
  /* C_P = C_N = 0: the rate is zero at every leak and load; one step of the
   * whole duration (zero error) leaves the leak's every bit. */
  const rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, 1e-6, 1e-10);
  const double leaks[] = {0.0, 0.0031, 0.0099};
  for (size_t i = 0; i < sizeof leaks / sizeof leaks[0]; i++) {
    long steps;
    assert_true(step_alone(&p, leaks[i], 0.0, 0.0, 80.0, &steps) == leaks[i]);
    assert_int_equal(steps, 1);
  }
}

static void an_entry_is_the_same_bits_whichever_others_run(void **state) {
  (void)state;
  /* The grid (one step for some entries, several rejections or landings on
   * the kink for others, A_L,max reached for the fastest) integrated
   * together and each entry alone: the same bits, and the rounds together
   * are the most any entry alone took. */
  static double a0[MAX_N], c_p[MAX_N], c_n[MAX_N], share[MAX_N], a[MAX_N];
  static unsigned char running[MAX_N];
  const size_t n = grid(a0, c_p, c_n, share, running);
  const rc_engine_params_t p = engine(RC_LEAK_INTEGRATOR_DP54, 1e-6, 1e-10);
  rc_engine_integrator_t *integ = rc_engine_integrator_create(&p, 1, n);
  memcpy(a, a0, n * sizeof(double));
  assert_int_equal(rc_engine_integrate(integ, a, c_p, c_n, share, running, STEP_S, NULL), RC_OK);
  const long together = rc_engine_integrator_last_steps(integ);
  rc_engine_integrator_destroy(integ);
  long most = 0, one_step = 0;
  for (size_t k = 0; k < n; k++) {
    long steps;
    const double alone = step_alone(&p, a0[k], c_p[k], c_n[k], share[k], &steps);
    assert_memory_equal(&alone, &a[k], sizeof alone);
    most = steps > most ? steps : most;
    one_step += steps == 1;
  }
  print_message("together %ld rounds; alone at most %ld steps, %ld of %zu in one\n", together,
                most, one_step, n);
  assert_int_equal(together, most);
  assert_true(most > 1 && one_step > 0); /* both kinds of entry are there */
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(tight_dp54_agrees_with_tight_cvode_over_loads_and_leaks),
      cmocka_unit_test(default_dp54_is_no_less_accurate_than_default_cvode),
      cmocka_unit_test(saturation_reached_mid_step_is_landed_on),
      cmocka_unit_test(single_engine_high_loads_agree),
      cmocka_unit_test(entries_are_held_at_max_leak_area),
      cmocka_unit_test(entries_that_are_off_stay_exactly_unchanged),
      cmocka_unit_test(blocks_use_their_own_engines_and_match_alone),
      cmocka_unit_test(failure_reports_and_leaves_input),
      cmocka_unit_test(create_refuses_unknown_integrators),
      cmocka_unit_test(steps_grow_with_the_accuracy_asked),
      cmocka_unit_test(whole_missions_at_the_defaults_beat_cvode_at_the_defaults),
      cmocka_unit_test(a_slowly_moving_entry_takes_one_whole_step),
      cmocka_unit_test(an_entry_with_a_zero_rate_stays_exactly),
      cmocka_unit_test(an_entry_is_the_same_bits_whichever_others_run),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
