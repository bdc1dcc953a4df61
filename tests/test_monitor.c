/* Health monitor (reconf/monitor.h): readings scatter around the truth as
 * the noise model says, one per unit in unit order, on any system; the
 * particle filter's 5-95% interval contains the true state in at least 80%
 * of (step, unit) cases over 100 true reference vessels; its moves keep the
 * parameter particles from collapsing; the reading model weighs readings
 * as the noise model says; it works on a three-genset system
 * with per-unit priors; the reference gives today's numbers bit for bit;
 * bad input is refused. */
#include "unit.h"

#include <stdlib.h>
#include <string.h>

#include "reconf/reconf.h"
#include "system_fixture.h"

#define N 100

static int is_leak(const rc_system_t *sys, size_t u) {
  return sys->group[sys->unit[u].group].kind == &rc_kind_boost_leak;
}

/* The unit's reading noise: its scenario key (reading_sd_m2 of a
 * boost_leak unit, reading_log_sd of an eccentricity one). */
static double noise_of(rc_system_t *sys, size_t u) {
  return is_leak(sys, u) ? BOOST(sys->unit[u]).reading_sd_m2 : ECC(sys->unit[u]).reading_log_sd;
}

/* 20000 readings of one true state: leak readings unbiased with sd
 * reading_sd_m2, eccentricity readings log-normal with sd reading_log_sd,
 * each unit's own. */
static void check_noise_model(rc_system_t *sys, const double *truth_state) {
  fixture_set_t truth;
  fixture_set(&truth, sys, 1, 1);
  for (size_t d = 0; d < sys->state_dim; d++) {
    truth.set.state[d][0] = truth_state[d];
  }
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  const int draws = 20000;
  double sum[RC_MAX_STATE_DIM] = {0}, sq[RC_MAX_STATE_DIM] = {0};
  for (int k = 0; k < draws; k++) {
    double r[RC_MAX_STATE_DIM];
    r[sys->state_dim < RC_MAX_STATE_DIM ? sys->state_dim : 0] = -7.0;
    rc_monitor_read(&p, sys, &truth.set, 0, &rng, r);
    if (sys->state_dim < RC_MAX_STATE_DIM) {
      assert_true(r[sys->state_dim] == -7.0); /* past the system's dimensions: untouched */
    }
    for (size_t u = 0; u < sys->units; u++) {
      const size_t d = sys->unit[u].state_dim;
      const double x = is_leak(sys, u) ? r[d] - truth_state[d] : log(r[d] / truth_state[d]);
      sum[d] += x;
      sq[d] += x * x;
    }
  }
  for (size_t u = 0; u < sys->units; u++) {
    const size_t d = sys->unit[u].state_dim;
    const double mean = sum[d] / draws;
    const double sd = sqrt(sq[d] / draws - mean * mean);
    const double want = noise_of(sys, u);
    assert_true(fabs(mean) < 4.0 * want / sqrt(draws));
    assert_true(fabs(sd - want) < 0.03 * want);
  }
  fixture_set_free(&truth);
}

/* The reading model weighs a reading as the noise model says: minus half
 * of z^2 summed over the dimensions read (normal in the leak's, log-normal
 * in the eccentricity's); a dimension not read counts for nothing, and a
 * reading the model cannot give is refused. */
static void the_reading_model_weighs_a_reading_by_the_noise_model(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys); /* E1 E2 (boost leak) M1 M2 (eccentricity) */
  rc_reading_model_t model;
  rc_monitor_reading_model(&sys, &model);
  assert_int_equal(model.dims, 4);
  assert_int_equal(model.kind[0], RC_READING_NORMAL);
  assert_int_equal(model.kind[3], RC_READING_LOG_NORMAL);
  assert_true(model.noise[0] == BOOST(sys.unit[0]).reading_sd_m2);
  assert_true(model.noise[2] == ECC(sys.unit[2]).reading_log_sd);
  fixture_set_t set;
  fixture_set(&set, &sys, 2, 2);
  const double x[4] = {3e-3, 1e-3, 0.5, 2e-4};
  for (size_t d = 0; d < 4; d++) {
    set.set.state[d][0] = x[d];
    set.set.state[d][1] = 2.0 * x[d];
  }
  const double r[4] = {3.1e-3, 0.9e-3, 0.55, 1.8e-4};
  double want = 0.0;
  for (size_t d = 0; d < 4; d++) {
    const double z = d < 2 ? (r[d] - x[d]) / model.noise[d] : log(r[d] / x[d]) / model.noise[d];
    want -= 0.5 * z * z;
  }
  assert_true(rc_monitor_reading_ok(&model, r));
  assert_true(fabs(rc_monitor_reading_loglik(&model, &set.set, 0, r) - want) <=
              1e-9 * fabs(want));
  /* the particle nearer the reading is the likelier */
  assert_true(rc_monitor_reading_loglik(&model, &set.set, 0, r) >
              rc_monitor_reading_loglik(&model, &set.set, 1, r));
  /* a reading at the particle's state has log-likelihood 0 */
  assert_true(rc_monitor_reading_loglik(&model, &set.set, 0, x) == 0.0);
  /* not read: ignored, and anything may stand there */
  rc_reading_model_t partial = model;
  partial.kind[0] = RC_READING_NONE;
  const double unread[4] = {NAN, x[1], x[2], x[3]};
  assert_true(rc_monitor_reading_ok(&partial, unread));
  assert_true(rc_monitor_reading_loglik(&partial, &set.set, 0, unread) == 0.0);
  /* refused: not finite where read, not positive where log-normal */
  assert_false(rc_monitor_reading_ok(&model, unread));
  const double negative[4] = {x[0], x[1], x[2], -1e-4};
  assert_false(rc_monitor_reading_ok(&model, negative));
  const double negative_leak[4] = {-1e-4, x[1], x[2], x[3]}; /* normal: any finite value */
  assert_true(rc_monitor_reading_ok(&model, negative_leak));
  fixture_set_free(&set);
}

static void readings_follow_the_noise_model(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  const double ref[] = {3e-3, 1e-3, 0.5, 2e-4};
  check_noise_model(&sys, ref);
  fixture_three_gensets(&sys); /* G1 G2 G3 M1 M2 */
  BOOST(sys.unit[2]).reading_sd_m2 = 3e-4; /* a noisier sensor on G3, a better one on M2 */
  ECC(sys.unit[4]).reading_log_sd = 0.01;
  const double gensets[] = {3e-3, 1e-3, 5e-3, 0.5, 2e-4};
  check_noise_model(&sys, gensets);
  fixture_three_motors(&sys); /* E1 E2 M1 M2 M3 */
  const double motors[] = {3e-3, 1e-3, 0.5, 2e-4, 4.0};
  check_noise_model(&sys, motors);
}

/* One random draw per unit, in unit order: Gaussian for a leak, the log of
 * a log-normal factor for an eccentricity. */
static void readings_draw_once_per_unit_in_unit_order(void **state) {
  (void)state;
  rc_system_t sys;
  fixture_three_motors(&sys);
  fixture_set_t truth;
  fixture_set(&truth, &sys, 1, 1);
  const double s[] = {3e-3, 1e-3, 0.5, 0.0, 4.0}; /* M2 at 0: floored, stays positive */
  for (size_t d = 0; d < sys.state_dim; d++) {
    truth.set.state[d][0] = s[d];
  }
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  rc_rng_t rng, mirror;
  rc_rng_seed(&rng, 9);
  rc_rng_seed(&mirror, 9);
  double r[RC_MAX_STATE_DIM];
  rc_monitor_read(&p, &sys, &truth.set, 0, &rng, r);
  for (size_t u = 0; u < sys.units; u++) {
    const size_t d = sys.unit[u].state_dim;
    if (is_leak(&sys, u)) {
      assert_true(r[d] == rc_rng_normal(&mirror, s[d], noise_of(&sys, u)));
    } else {
      const double e = s[d] > 1e-300 ? s[d] : 1e-300;
      assert_true(r[d] == e * exp(rc_rng_normal(&mirror, 0.0, noise_of(&sys, u))));
      assert_true(r[d] > 0.0);
    }
  }
  /* The next draws agree: exactly one per unit was taken. */
  assert_true(rc_rng_uniform(&rng) == rc_rng_uniform(&mirror));
  fixture_set_free(&truth);
}

/* Weighted quantile of one state dimension (the filter's weights may be
 * unequal between resamplings). */
static double weighted_quantile(const rc_particles_t *set, size_t d, double q) {
  size_t order[N];
  for (size_t i = 0; i < set->count; i++) {
    order[i] = i;
  }
  for (size_t i = 1; i < set->count; i++) { /* insertion sort by value */
    size_t k = order[i], j = i;
    while (j > 0 && set->state[d][order[j - 1]] > set->state[d][k]) {
      order[j] = order[j - 1];
      j--;
    }
    order[j] = k;
  }
  double cumulative = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    cumulative += set->weight[order[i]];
    if (cumulative >= q) {
      return set->state[d][order[i]];
    }
  }
  return set->state[d][order[set->count - 1]];
}

typedef struct {
  size_t covered;
  size_t cases;
  size_t distinct_params; /* distinct values of parameter 4 at the end, summed over runs */
} coverage_t;

static int compare(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static size_t distinct(const double *v, size_t n, double *scratch) {
  memcpy(scratch, v, n * sizeof(double));
  qsort(scratch, n, sizeof(double), compare);
  size_t k = n ? 1 : 0;
  for (size_t i = 1; i < n; i++) {
    k += scratch[i] != scratch[i - 1];
  }
  return k;
}

/* `runs` true vehicles of `sys` under its standard configuration, filtered
 * over the reference mission. */
static coverage_t run_filter(const rc_system_t *sys, int runs, unsigned moves) {
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  rc_mission_t mission;
  assert_int_equal(rc_mission_build(&mission, &sc.vessel, sys, sc.speed_mps, sc.steps), RC_OK);
  rc_powerchain_t *pc = rc_powerchain_create(sys, N);
  rc_powerchain_t *pc1 = rc_powerchain_create(sys, 1);
  assert_non_null(pc);
  assert_non_null(pc1);
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  p.moves = moves;
  rc_filter_t *filter = rc_filter_create(&p, sys, pc, N);
  assert_non_null(filter);
  fixture_set_t est, truth;
  fixture_set(&est, sys, N, 0);
  fixture_set(&truth, sys, 1, 0);
  double sorted[N];
  coverage_t c = {0};
  const int cfg = rc_system_standard(sys);
  assert_true(cfg >= 0);
  for (int run = 1; run <= runs; run++) {
    rc_rng_t truth_rng, rng;
    rc_rng_seed(&truth_rng, 1000 + (uint64_t)run);
    rc_rng_seed(&rng, (uint64_t)run);
    assert_int_equal(rc_particles_sample_prior(&truth.set, 1, sys, &truth_rng), RC_OK);
    assert_int_equal(rc_particles_sample_prior(&est.set, N, sys, &rng), RC_OK);
    assert_int_equal(rc_filter_start(filter, &est.set), RC_OK);
    for (size_t t = 0; t < mission.steps; t++) {
      assert_int_equal(
          rc_powerchain_transition(pc1, &truth.set, &truth.set, (size_t)cfg, &mission.demand[t]),
          RC_OK);
      double reading[RC_MAX_STATE_DIM];
      rc_monitor_read(&p, sys, &truth.set, 0, &truth_rng, reading);
      assert_int_equal(rc_filter_step(filter, &est.set, cfg, &mission.demand[t], reading, &rng),
                       RC_OK);
      for (size_t d = 0; d < sys->state_dim; d++) {
        const double lo = weighted_quantile(&est.set, d, 0.05);
        const double hi = weighted_quantile(&est.set, d, 0.95);
        const double x = truth.set.state[d][0];
        c.covered += x >= lo && x <= hi;
        c.cases++;
      }
    }
    /* The first motor's alpha (alpha_1 on the reference). */
    const rc_unit_t *m1 = &sys->unit[sys->group[1].first_unit];
    c.distinct_params += distinct(est.set.param[m1->param_dim], N, sorted);
  }
  rc_filter_destroy(filter);
  rc_powerchain_destroy(pc);
  rc_powerchain_destroy(pc1);
  fixture_set_free(&est);
  fixture_set_free(&truth);
  return c;
}

static void interval_contains_the_truth_in_80_percent_over_100_vehicles(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  coverage_t c = run_filter(&sys, 100, 3);
  assert_int_equal(c.cases, 100 * 16 * 4);
  const double coverage = (double)c.covered / (double)c.cases;
  print_message("coverage %.3f over %zu (step, unit) cases\n", coverage, c.cases);
  assert_true(coverage >= 0.80);
}

static void moves_keep_the_parameter_particles_apart(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  coverage_t moved = run_filter(&sys, 10, 3);
  coverage_t frozen = run_filter(&sys, 10, 0);
  print_message("distinct alpha_1 values after 16 steps: %zu moved, %zu without moves (of %d)\n",
                moved.distinct_params / 10, frozen.distinct_params / 10, N);
  assert_true(moved.distinct_params / 10 >= N / 4);
  assert_true(frozen.distinct_params < moved.distinct_params);
}

/* Three gensets, G3 (60 kW) with a prior and initial leak of its own: the
 * filter tracks all five units. */
static void filter_tracks_every_unit_of_a_three_genset_system(void **state) {
  (void)state;
  rc_system_t sys;
  fixture_three_gensets(&sys);
  rc_unit_t *g3 = &sys.unit[2];
  assert_string_equal(g3->name, "G3");
  BOOST(*g3).c_p_mean *= 1.5;
  BOOST(*g3).c_n_sd *= 2.0;
  BOOST(*g3).leak_area_m2 = 1e-3;
  coverage_t c = run_filter(&sys, 20, 3);
  assert_int_equal(c.cases, 20 * 16 * 5);
  const double coverage = (double)c.covered / (double)c.cases;
  print_message("three gensets: coverage %.3f over %zu (step, unit) cases\n", coverage, c.cases);
  assert_true(coverage >= 0.75);
  assert_true(c.distinct_params / 20 >= N / 4);
}

/* Recorded from today's main before the system became generic (the
 * two-engine, two-motor code): 30 particles (seed 7), a true vehicle (seed
 * 1007), configuration (5 t + 8) mod 9 at step t. Per step: the readings,
 * a checksum of the estimate (fixture_checksum) and the accepted moves.
 * The checksums were recorded again when the leak integrator began to pack
 * the entries that move into a shorter CVODE vector (engine.c: the sums in
 * CVODE's norms run in another order); the new ones must stay within
 * rounding of the earlier ones, which are kept. */
typedef struct {
  int config;
  double reading[4];
  double checksum;
  double checksum_unpacked; /* recorded before the leak integrator packed its entries */
  size_t accepted;
} golden_step_t;

static const golden_step_t golden[16] = {
    {8, {0x1.33dedf9a45feap-11, 0x1.1bd9d60a9a2cp-11, 0x1.2d6d8f6121937p-9, 0x1.965abbba95a72p-17},
     0x1.0778fb5ebdc88p+5, 0x1.0778fb5ebdc88p+5, 56},
    {4, {0x1.83057279034e6p-12, 0x1.6dd8290058294p-9, 0x1.518d08d97d28dp-9, 0x1.6c92b400ecddcp-14},
     0x1.0ce3fa055426bp+5, 0x1.0ce3fa055426bp+5, 116},
    {0, {0x1.9c4a5f08bfa03p-10, 0x1.65a8bd92785d5p-9, 0x1.e0c95c28a6849p-8, 0x1.5affd2ed79a4bp-14},
     0x1.1121a7e65aa58p+5, 0x1.1121a7e65aa58p+5, 169},
    {5, {0x1.a424f81f3c9dep-10, 0x1.29a9e26e2b4ddp-8, 0x1.3525c902cbbe7p-6, 0x1.b242b34984879p-13},
     0x1.1a715ad3a6632p+5, 0x1.1a715ad3a6632p+5, 222},
    {1, {0x1.5c060dbfa65cap-9, 0x1.30fb5bf30cfe2p-8, 0x1.4a8b3849d543dp-6, 0x1.8d9bc34df6209p-11},
     0x1.1b1a91942bd8cp+5, 0x1.1b1a91942bd8cp+5, 267},
    {6, {0x1.ad2e778c25273p-9, 0x1.46834457a3b3p-8, 0x1.c536e7262a7f7p-4, 0x1.89c7ad0e79e8bp-11},
     0x1.5c1e9e3968b85p+5, 0x1.5c1e9e3968b85p+5, 321},
    {2, {0x1.11fd009227e4cp-8, 0x1.4edb231d83cd3p-8, 0x1.ddd966bbb66b5p-4, 0x1.baff7aefed142p-11},
     0x1.616a9afa95b08p+5, 0x1.616a9afa95b0ap+5, 375},
    {7, {0x1.478060009c871p-8, 0x1.8bd98989f8666p-8, 0x1.f899f2edbee22p-4, 0x1.a74b9520ac94dp-8},
     0x1.67753e3ebd22fp+5, 0x1.67753e3ebd22fp+5, 430},
    {3, {0x1.351f026ab6902p-8, 0x1.b5df6ed291b1fp-8, 0x1.ae1f9724b1aafp-2, 0x1.a38533b7dd1fdp-8},
     0x1.2212c14c075a2p+6, 0x1.2212c14c075a2p+6, 480},
    {8, {0x1.710d68b90aaa8p-8, 0x1.e8527d1a8d787p-8, 0x1.0b0f855661d64p+0, 0x1.c491e60ca8fb7p-7},
     0x1.f3a7783c19003p+6, 0x1.f3a7783c19003p+6, 536},
    {4, {0x1.659718a78e5f5p-8, 0x1.06a76ba068bf2p-7, 0x1.c530069286a35p-1, 0x1.822a838a29aeap-5},
     0x1.fde02ef55ad42p+6, 0x1.fde02ef55ad42p+6, 588},
    {0, {0x1.bc5291fd03485p-8, 0x1.0602bed1d76ep-7, 0x1.0f2b1e067a1efp+3, 0x1.91cdcae045523p-5},
     0x1.912a04c4b4cf1p+9, 0x1.912a04c4b4cf1p+9, 647},
    {5, {0x1.a5774fecc872ap-8, 0x1.1fcff4a21241p-7, 0x1.1c30249d7c216p+3, 0x1.b3df09879ceb4p-5},
     0x1.b4406a77043dcp+9, 0x1.b4406a77043dcp+9, 697},
    {1, {0x1.f036b4994cc16p-8, 0x1.18d59f35c200ap-7, 0x1.25a8727fb9e12p+3, 0x1.077e88faf3b9fp-1},
     0x1.cd9751b00fa8bp+9, 0x1.cd9751b00fa8bp+9, 741},
    {6, {0x1.fb733bfe841dfp-8, 0x1.2437911cb378bp-7, 0x1.d0de0c8771165p+4, 0x1.08f89147155bep-1},
     0x1.4d75aff8f9fap+11, 0x1.4d75aff8f9fap+11, 785},
    {2, {0x1.18d2d53dd6a51p-7, 0x1.252655642bbdp-7, 0x1.cc2835f6361c7p+4, 0x1.29fd572f71798p+2},
     0x1.8d6c0502b71c2p+11, 0x1.8d6c0502b71c2p+11, 829},
};

static void reference_readings_and_estimates_are_todays_bit_for_bit(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  fixture_leaks_on_cvode(&sc.system);
  const rc_system_t *sys = &sc.system;
  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&sc, &mission), RC_OK);
  const size_t n = 30;
  rc_powerchain_t *pc = rc_powerchain_create(sys, n);
  rc_powerchain_t *pc1 = rc_powerchain_create(sys, 1);
  assert_non_null(pc);
  assert_non_null(pc1);
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  rc_filter_t *f = rc_filter_create(&p, sys, pc, n);
  assert_non_null(f);
  fixture_set_t est, truth;
  fixture_set(&est, sys, n, 0);
  fixture_set(&truth, sys, 1, 0);
  rc_rng_t truth_rng, rng;
  rc_rng_seed(&truth_rng, 1007);
  rc_rng_seed(&rng, 7);
  assert_int_equal(rc_particles_sample_prior(&truth.set, 1, sys, &truth_rng), RC_OK);
  assert_int_equal(rc_particles_sample_prior(&est.set, n, sys, &rng), RC_OK);
  assert_int_equal(rc_filter_start(f, &est.set), RC_OK);
  for (size_t t = 0; t < mission.steps; t++) {
    const int c = (int)((t * 5 + 8) % 9);
    assert_int_equal(c, golden[t].config);
    assert_int_equal(
        rc_powerchain_transition(pc1, &truth.set, &truth.set, (size_t)c, &mission.demand[t]),
        RC_OK);
    double r[RC_MAX_STATE_DIM];
    rc_monitor_read(&p, sys, &truth.set, 0, &truth_rng, r);
    assert_int_equal(rc_filter_step(f, &est.set, c, &mission.demand[t], r, &rng), RC_OK);
    size_t resamplings, accepted, proposed;
    rc_filter_counts(f, &resamplings, &accepted, &proposed);
    for (size_t d = 0; d < 4; d++) {
      if (r[d] != golden[t].reading[d]) {
        fail_msg("step %zu reading %zu: %a, today %a", t, d, r[d], golden[t].reading[d]);
      }
    }
    if (fixture_checksum(&est.set) != golden[t].checksum) {
      fail_msg("step %zu estimate checksum %a, today %a", t, fixture_checksum(&est.set),
               golden[t].checksum);
    }
    assert_close(golden[t].checksum, golden[t].checksum_unpacked, 1e-11, 0.0);
    assert_int_equal(accepted, golden[t].accepted);
    assert_int_equal(resamplings, t + 1);
    assert_int_equal(proposed, (t + 1) * p.moves * n);
  }
  rc_filter_destroy(f);
  rc_powerchain_destroy(pc);
  rc_powerchain_destroy(pc1);
  fixture_set_free(&est);
  fixture_set_free(&truth);
}

static void bad_input_is_refused_and_changes_nothing(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  const rc_system_t *sys = &sc.system;
  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&sc, &mission), RC_OK);
  rc_powerchain_t *pc = rc_powerchain_create(sys, 4);
  assert_non_null(pc);
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  assert_null(rc_filter_create(&p, sys, pc, 5)); /* workspace of another size */
  assert_null(rc_filter_create(NULL, sys, pc, 4));
  assert_null(rc_filter_create(&p, NULL, pc, 4));
  assert_null(rc_filter_create(&p, sys, NULL, 4));
  /* A workspace for another system's layout. */
  rc_system_t gensets;
  fixture_three_gensets(&gensets);
  rc_powerchain_t *other = rc_powerchain_create(&gensets, 4);
  assert_non_null(other);
  assert_null(rc_filter_create(&p, sys, other, 4));
  assert_null(rc_filter_create(&p, &gensets, pc, 4));
  rc_filter_t *filter = rc_filter_create(&p, sys, pc, 4);
  assert_non_null(filter);
  fixture_set_t set;
  fixture_set(&set, sys, 4, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_particles_sample_prior(&set.set, 4, sys, &rng), RC_OK);
  assert_int_equal(rc_filter_start(filter, &set.set), RC_OK);
  const size_t m1 = sys->unit[rc_system_find_unit(sys, "M1")].state_dim;
  const size_t e2 = sys->unit[rc_system_find_unit(sys, "E2")].state_dim;
  const double kept = set.set.state[m1][2];
  double reading[RC_MAX_STATE_DIM] = {0.0, 0.0, 2e-3, 1e-5};
  const int cfg = rc_system_standard(sys);
  reading[e2] = NAN;
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &mission.demand[0], reading, &rng),
                   RC_E_INVALID_ARG);
  reading[e2] = 0.0;
  reading[m1] = -1.0;
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &mission.demand[0], reading, &rng),
                   RC_E_INVALID_ARG);
  reading[m1] = 0.0; /* an eccentricity must be positive */
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &mission.demand[0], reading, &rng),
                   RC_E_INVALID_ARG);
  reading[m1] = 2e-3;
  assert_int_equal(rc_filter_step(filter, &set.set, -1, &mission.demand[0], reading, &rng),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_filter_step(filter, &set.set, (int)sys->configurations,
                                  &mission.demand[0], reading, &rng),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, NULL, reading, &rng), RC_E_INVALID_ARG);
  assert_true(set.set.state[m1][2] == kept);
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &mission.demand[0], reading, &rng),
                   RC_OK);
  assert_true(set.set.state[m1][2] != kept);
  /* A set of another size. */
  set.set.count = 3;
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &mission.demand[1], reading, &rng),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_filter_start(filter, &set.set), RC_E_INVALID_ARG);
  rc_filter_destroy(filter);
  rc_filter_destroy(NULL);
  rc_powerchain_destroy(pc);
  rc_powerchain_destroy(other);
  fixture_set_free(&set);
}

/* The refusals the other test leaves out: no particles, a workspace whose
 * configuration list differs, a set of another system's dimensions, each
 * missing argument; and a filter that has taken a whole mission's steps. */
static void filter_refuses_other_layouts_and_a_step_past_the_longest_mission(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  const rc_system_t *sys = &sc.system;
  rc_powerchain_t *pc = rc_powerchain_create(sys, 4);
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  p.moves = 1;
  assert_null(rc_filter_create(&p, sys, pc, 0));
  rc_system_t fewer = *sys;
  unsigned char keep[RC_MAX_CONFIGURATIONS];
  memset(keep, 1, sizeof keep);
  keep[0] = 0;
  assert_int_equal(rc_system_restrict(&fewer, keep), RC_OK);
  assert_null(rc_filter_create(&p, &fewer, pc, 4)); /* 8 configurations against 9 */
  rc_filter_t *filter = rc_filter_create(&p, sys, pc, 4);
  assert_non_null(filter);
  fixture_set_t set, other;
  fixture_set(&set, sys, 4, 0);
  rc_system_t gensets;
  fixture_three_gensets(&gensets);
  fixture_set(&other, &gensets, 4, 4);
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_particles_sample_prior(&set.set, 4, sys, &rng), RC_OK);
  assert_int_equal(rc_filter_start(NULL, &set.set), RC_E_INVALID_ARG);
  assert_int_equal(rc_filter_start(filter, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_filter_start(filter, &other.set), RC_E_SIZE_MISMATCH);
  assert_int_equal(rc_filter_start(filter, &set.set), RC_OK);
  const rc_demand_t demand = {.stage = {20.0, 30.0}};
  double reading[RC_MAX_STATE_DIM] = {0.0, 0.0, 2e-3, 1e-5};
  const int cfg = rc_system_standard(sys);
  assert_int_equal(rc_filter_step(NULL, &set.set, cfg, &demand, reading, &rng), RC_E_INVALID_ARG);
  assert_int_equal(rc_filter_step(filter, NULL, cfg, &demand, reading, &rng), RC_E_INVALID_ARG);
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &demand, NULL, &rng), RC_E_INVALID_ARG);
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &demand, reading, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_filter_step(filter, &other.set, cfg, &demand, reading, &rng),
                   RC_E_SIZE_MISMATCH);
  /* the filter keeps every step's reading: a 65th step has no room */
  for (size_t t = 0; t < RC_MAX_STEPS; t++) {
    assert_int_equal(rc_filter_step(filter, &set.set, cfg, &demand, reading, &rng), RC_OK);
  }
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &demand, reading, &rng), RC_E_CAPACITY);
  rc_filter_destroy(filter);
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
  fixture_set_free(&other);
}

/* A parameter whose prior has no spread stays where it is through the moves, and
 * a particle with an eccentricity of 0 (below the log-normal's floor) is
 * still weighted: every weight finite, their sum 1. */
static void fixed_parameters_stay_and_zero_eccentricities_are_weighted(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  rc_system_t sys = sc.system;
  const size_t m1 = (size_t)rc_system_find_unit(&sys, "M1");
  ECC(sys.unit[m1]).alpha_sd = 0.0;
  rc_powerchain_t *pc = rc_powerchain_create(&sys, 8);
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  rc_filter_t *filter = rc_filter_create(&p, &sys, pc, 8);
  assert_non_null(filter);
  fixture_set_t set;
  fixture_set(&set, &sys, 8, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 2);
  assert_int_equal(rc_particles_sample_prior(&set.set, 8, &sys, &rng), RC_OK);
  const size_t alpha = sys.unit[m1].param_dim, ecc = sys.unit[m1].state_dim;
  const double fixed = set.set.param[alpha][0];
  for (size_t i = 0; i < 8; i++) {
    assert_true(set.set.param[alpha][i] == fixed); /* no spread: every draw the mean */
  }
  set.set.state[ecc][3] = 0.0;
  assert_int_equal(rc_filter_start(filter, &set.set), RC_OK);
  const rc_demand_t demand = {.stage = {20.0, 30.0}};
  double reading[RC_MAX_STATE_DIM] = {0.0, 0.0, 2e-3, 1e-5};
  for (size_t t = 0; t < 3; t++) {
    assert_int_equal(rc_filter_step(filter, &set.set, rc_system_standard(&sys), &demand, reading,
                                    &rng),
                     RC_OK);
  }
  double total = 0.0;
  for (size_t i = 0; i < 8; i++) {
    /* the moves' spread is computed, not known to be 0: it keeps the value
     * to rounding (a mean of equal values that is not exact) */
    assert_close(set.set.param[alpha][i], fixed, 1e-12, 0.0);
    assert_true(isfinite(set.set.weight[i]));
    total += set.set.weight[i];
  }
  assert_close(total, 1.0, 1e-12, 0.0);
  rc_filter_destroy(filter);
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(readings_follow_the_noise_model),
      cmocka_unit_test(the_reading_model_weighs_a_reading_by_the_noise_model),
      cmocka_unit_test(readings_draw_once_per_unit_in_unit_order),
      cmocka_unit_test(interval_contains_the_truth_in_80_percent_over_100_vehicles),
      cmocka_unit_test(moves_keep_the_parameter_particles_apart),
      cmocka_unit_test(filter_tracks_every_unit_of_a_three_genset_system),
      cmocka_unit_test(reference_readings_and_estimates_are_todays_bit_for_bit),
      cmocka_unit_test(bad_input_is_refused_and_changes_nothing),
      cmocka_unit_test(filter_refuses_other_layouts_and_a_step_past_the_longest_mission),
      cmocka_unit_test(fixed_parameters_stay_and_zero_eccentricities_are_weighted),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
