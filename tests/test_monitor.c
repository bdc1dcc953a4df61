/* Health monitor: readings scatter around the truth as the noise model says;
 * the particle filter's 5-95% interval contains the true state in at least
 * 80% of (step, unit) cases over 100 true vehicles; its moves keep the
 * parameter particles from collapsing; bad input is refused. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "reconf/reconf.h"

#define N 100

typedef struct {
  void *mem;
  rc_particles_t set;
} owned_t;

static void make(owned_t *o, size_t n) {
  o->mem = malloc(rc_particles_bytes(n));
  assert_non_null(o->mem);
  assert_int_equal(rc_particles_init(&o->set, n, o->mem, rc_particles_bytes(n)), RC_OK);
}

static void readings_follow_the_noise_model(void **state) {
  (void)state;
  owned_t truth;
  make(&truth, 1);
  truth.set.count = 1;
  const double s[RC_STATE_DIM] = {3e-3, 1e-3, 0.5, 2e-4};
  for (int d = 0; d < RC_STATE_DIM; d++) {
    truth.set.state[d][0] = s[d];
  }
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  const int draws = 20000;
  double sum[RC_STATE_DIM] = {0}, sq[RC_STATE_DIM] = {0};
  for (int k = 0; k < draws; k++) {
    double r[RC_STATE_DIM];
    rc_monitor_read(&p, &truth.set, 0, &rng, r);
    for (int d = 0; d < RC_STATE_DIM; d++) {
      const double x = d < RC_E1 ? r[d] - s[d] : log(r[d] / s[d]);
      sum[d] += x;
      sq[d] += x * x;
    }
  }
  for (int d = 0; d < RC_STATE_DIM; d++) {
    const double mean = sum[d] / draws;
    const double sd = sqrt(sq[d] / draws - mean * mean);
    const double want = d < RC_E1 ? p.leak_sd_m2 : p.ecc_log_sd;
    assert_true(fabs(mean) < 4.0 * want / sqrt(draws));
    assert_true(fabs(sd - want) < 0.03 * want);
  }
  free(truth.mem);
}

/* Weighted quantile of one state dimension (the filter's weights may be
 * unequal between resamplings). */
static double weighted_quantile(const rc_particles_t *set, int d, double q) {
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
  size_t distinct_params; /* distinct alpha_1 values at the end, summed over runs */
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

/* `runs` true vehicles under the standard configuration, filtered. */
static coverage_t run_filter(int runs, unsigned moves) {
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&sc, &mission), RC_OK);
  rc_propulsion_t *prop = rc_propulsion_create(&sc.propulsion, N);
  rc_propulsion_t *prop1 = rc_propulsion_create(&sc.propulsion, 1);
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  p.moves = moves;
  rc_filter_t *filter = rc_filter_create(&p, &sc.priors, prop, N);
  assert_non_null(filter);
  owned_t est, truth;
  make(&est, N);
  make(&truth, 1);
  double sorted[N];
  coverage_t c = {0};
  const rc_configuration_t cfg = rc_configuration_standard();
  for (int run = 1; run <= runs; run++) {
    rc_rng_t truth_rng, rng;
    rc_rng_seed(&truth_rng, 1000 + (uint64_t)run);
    rc_rng_seed(&rng, (uint64_t)run);
    assert_int_equal(
        rc_particles_sample_prior(&truth.set, 1, sc.initial_state, &sc.priors, &truth_rng), RC_OK);
    assert_int_equal(rc_particles_sample_prior(&est.set, N, sc.initial_state, &sc.priors, &rng),
                     RC_OK);
    assert_int_equal(rc_filter_start(filter, &est.set), RC_OK);
    for (size_t t = 0; t < mission.steps; t++) {
      assert_int_equal(rc_propulsion_transition(prop1, &truth.set, &truth.set, cfg,
                                                &mission.demand[t]),
                       RC_OK);
      double reading[RC_STATE_DIM];
      rc_monitor_read(&p, &truth.set, 0, &truth_rng, reading);
      assert_int_equal(rc_filter_step(filter, &est.set, cfg, &mission.demand[t], reading, &rng),
                       RC_OK);
      for (int d = 0; d < RC_STATE_DIM; d++) {
        const double lo = weighted_quantile(&est.set, d, 0.05);
        const double hi = weighted_quantile(&est.set, d, 0.95);
        const double x = truth.set.state[d][0];
        c.covered += x >= lo && x <= hi;
        c.cases++;
      }
    }
    c.distinct_params += distinct(est.set.param[RC_ALPHA1], N, sorted);
  }
  rc_filter_destroy(filter);
  rc_propulsion_destroy(prop);
  rc_propulsion_destroy(prop1);
  free(est.mem);
  free(truth.mem);
  return c;
}

static void interval_contains_the_truth_in_80_percent_over_100_vehicles(void **state) {
  (void)state;
  coverage_t c = run_filter(100, 3);
  assert_int_equal(c.cases, 100 * 16 * 4);
  const double coverage = (double)c.covered / (double)c.cases;
  print_message("coverage %.3f over %zu (step, unit) cases\n", coverage, c.cases);
  assert_true(coverage >= 0.80);
}

static void moves_keep_the_parameter_particles_apart(void **state) {
  (void)state;
  coverage_t moved = run_filter(10, 3);
  coverage_t frozen = run_filter(10, 0);
  print_message("distinct alpha_1 values after 16 steps: %zu moved, %zu without moves (of %d)\n",
                moved.distinct_params / 10, frozen.distinct_params / 10, N);
  assert_true(moved.distinct_params / 10 >= N / 4);
  assert_true(frozen.distinct_params < moved.distinct_params);
}

static void bad_input_is_refused_and_changes_nothing(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&sc, &mission), RC_OK);
  rc_propulsion_t *prop = rc_propulsion_create(&sc.propulsion, 4);
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  assert_null(rc_filter_create(&p, &sc.priors, prop, 5)); /* workspace of another size */
  rc_filter_t *filter = rc_filter_create(&p, &sc.priors, prop, 4);
  assert_non_null(filter);
  owned_t set;
  make(&set, 4);
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_particles_sample_prior(&set.set, 4, sc.initial_state, &sc.priors, &rng),
                   RC_OK);
  assert_int_equal(rc_filter_start(filter, &set.set), RC_OK);
  const double kept = set.set.state[RC_E1][2];
  double reading[RC_STATE_DIM] = {0.0, 0.0, 2e-3, 1e-5};
  const rc_configuration_t cfg = rc_configuration_standard();
  reading[RC_L2] = NAN;
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &mission.demand[0], reading, &rng),
                   RC_E_INVALID_ARG);
  reading[RC_L2] = 0.0;
  reading[RC_E1] = -1.0;
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &mission.demand[0], reading, &rng),
                   RC_E_INVALID_ARG);
  assert_true(set.set.state[RC_E1][2] == kept);
  reading[RC_E1] = 2e-3;
  assert_int_equal(rc_filter_step(filter, &set.set, cfg, &mission.demand[0], reading, &rng),
                   RC_OK);
  assert_true(set.set.state[RC_E1][2] != kept);
  rc_filter_destroy(filter);
  rc_propulsion_destroy(prop);
  free(set.mem);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(readings_follow_the_noise_model),
      cmocka_unit_test(interval_contains_the_truth_in_80_percent_over_100_vehicles),
      cmocka_unit_test(moves_keep_the_parameter_particles_apart),
      cmocka_unit_test(bad_input_is_refused_and_changes_nothing),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
