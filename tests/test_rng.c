/* Seeded generator (reconf/rng.h): reproducibility and the distributions. */
#include "unit.h"

#include "reconf/rng.h"

#define DRAWS 200000

static void same_seed_gives_same_stream(void **state) {
  (void)state;
  rc_rng_t a, b;
  rc_rng_seed(&a, 12345);
  rc_rng_seed(&b, 12345);
  for (int i = 0; i < 1000; i++) {
    assert_true(rc_rng_next(&a) == rc_rng_next(&b));
  }
  /* Mixed calls stay in step too (normal caches a spare deviate). */
  for (int i = 0; i < 1000; i++) {
    assert_true(rc_rng_normal(&a, 0.0, 1.0) == rc_rng_normal(&b, 0.0, 1.0));
    assert_true(rc_rng_uniform(&a) == rc_rng_uniform(&b));
    assert_int_equal(rc_rng_below(&a, 1000), rc_rng_below(&b, 1000));
  }
}

static void reseeding_restarts_the_stream_and_drops_the_cached_normal(void **state) {
  (void)state;
  rc_rng_t r;
  rc_rng_seed(&r, 7);
  const double first = rc_rng_normal(&r, 0.0, 1.0); /* leaves a spare deviate behind */
  const uint64_t after = rc_rng_next(&r);
  rc_rng_seed(&r, 7);
  assert_true(rc_rng_normal(&r, 0.0, 1.0) == first);
  assert_true(rc_rng_next(&r) == after);
}

static void different_seeds_give_different_streams(void **state) {
  (void)state;
  /* Neighbouring seeds, seed 0 included: the first 64 outputs of each pair
   * of streams have nothing in common. */
  enum { SEEDS = 8, LEN = 64 };
  uint64_t out[SEEDS][LEN];
  for (int s = 0; s < SEEDS; s++) {
    rc_rng_t r;
    rc_rng_seed(&r, (uint64_t)s);
    for (int i = 0; i < LEN; i++) {
      out[s][i] = rc_rng_next(&r);
    }
  }
  for (int s = 0; s < SEEDS; s++) {
    for (int t = s + 1; t < SEEDS; t++) {
      for (int i = 0; i < LEN; i++) {
        for (int j = 0; j < LEN; j++) {
          assert_true(out[s][i] != out[t][j]);
        }
      }
    }
  }
}

static void seed_zero_gives_a_working_generator(void **state) {
  (void)state;
  rc_rng_t r;
  rc_rng_seed(&r, 0);
  int nonzero = 0;
  uint64_t previous = rc_rng_next(&r);
  int changes = 0;
  for (int i = 0; i < 100; i++) {
    uint64_t x = rc_rng_next(&r);
    nonzero += x != 0;
    changes += x != previous;
    previous = x;
  }
  assert_int_equal(nonzero, 100);
  assert_int_equal(changes, 100);
}

static void uniform_lies_in_unit_interval_with_mean_one_half(void **state) {
  (void)state;
  rc_rng_t r;
  rc_rng_seed(&r, 2024);
  double sum = 0.0, sum_sq = 0.0;
  double lo = 1.0, hi = 0.0;
  long bins[10] = {0};
  for (int i = 0; i < DRAWS; i++) {
    double u = rc_rng_uniform(&r);
    assert_true(u >= 0.0 && u < 1.0);
    sum += u;
    sum_sq += u * u;
    lo = u < lo ? u : lo;
    hi = u > hi ? u : hi;
    bins[(int)(u * 10.0)]++;
  }
  const double mean = sum / DRAWS;
  const double var = sum_sq / DRAWS - mean * mean;
  /* Standard error of the mean sqrt(1/12/N); allow 5 of them. */
  assert_close(mean, 0.5, 0.0, 5.0 * sqrt(1.0 / 12.0 / DRAWS));
  assert_close(var, 1.0 / 12.0, 0.02, 0.0);
  assert_true(lo < 1e-4 && hi > 1.0 - 1e-4);
  /* Chi-square over 10 equal bins, 9 degrees of freedom: 99.9% quantile 27.9. */
  double chi2 = 0.0;
  const double expected = DRAWS / 10.0;
  for (int b = 0; b < 10; b++) {
    chi2 += (bins[b] - expected) * (bins[b] - expected) / expected;
  }
  assert_true(chi2 < 27.9);
}

static void normal_has_the_requested_mean_and_standard_deviation(void **state) {
  (void)state;
  rc_rng_t r;
  rc_rng_seed(&r, 99);
  const double mu = 3.0, sd = 2.0;
  double sum = 0.0, sum_sq = 0.0;
  long within_one_sd = 0;
  for (int i = 0; i < DRAWS; i++) {
    double x = rc_rng_normal(&r, mu, sd);
    assert_true(isfinite(x));
    sum += x;
    sum_sq += x * x;
    within_one_sd += fabs(x - mu) < sd;
  }
  const double mean = sum / DRAWS;
  const double sample_sd = sqrt(sum_sq / DRAWS - mean * mean);
  assert_close(mean, mu, 0.0, 5.0 * sd / sqrt(DRAWS));
  assert_close(sample_sd, sd, 0.0, 5.0 * sd / sqrt(2.0 * DRAWS));
  /* P(|Z| < 1) = erf(1/sqrt 2); binomial standard error. */
  const double p = erf(1.0 / sqrt(2.0));
  assert_close((double)within_one_sd / DRAWS, p, 0.0, 5.0 * sqrt(p * (1 - p) / DRAWS));
}

static void normal_with_zero_sd_returns_the_mean(void **state) {
  (void)state;
  rc_rng_t r;
  rc_rng_seed(&r, 5);
  for (int i = 0; i < 10; i++) {
    assert_true(rc_rng_normal(&r, -1.25, 0.0) == -1.25);
  }
}

static void below_stays_in_range_and_hits_every_value(void **state) {
  (void)state;
  rc_rng_t r;
  rc_rng_seed(&r, 31);
  for (int i = 0; i < 1000; i++) {
    assert_int_equal(rc_rng_below(&r, 1), 0);
  }
  enum { N = 7, TRIES = 70000 };
  long hits[N] = {0};
  for (int i = 0; i < TRIES; i++) {
    uint32_t x = rc_rng_below(&r, N);
    assert_true(x < N);
    hits[x]++;
  }
  const double p = 1.0 / N;
  for (int v = 0; v < N; v++) {
    assert_close((double)hits[v] / TRIES, p, 0.0, 5.0 * sqrt(p * (1 - p) / TRIES));
  }
  /* Large bounds, including the worst case for rejection (just above 2^31). */
  const uint32_t bounds[] = {UINT32_MAX, 0x80000001u, 1000000007u};
  for (size_t b = 0; b < sizeof bounds / sizeof bounds[0]; b++) {
    int upper_half = 0;
    for (int i = 0; i < 2000; i++) {
      uint32_t x = rc_rng_below(&r, bounds[b]);
      assert_true(x < bounds[b]);
      upper_half += x >= bounds[b] / 2;
    }
    assert_in_range(upper_half, 850, 1150);
  }
}

static void split_child_is_reproducible_and_differs_from_parent(void **state) {
  (void)state;
  rc_rng_t p1, p2, c1, c2;
  rc_rng_seed(&p1, 77);
  rc_rng_seed(&p2, 77);
  rc_rng_split(&p1, &c1);
  rc_rng_split(&p2, &c2);
  int same_as_parent = 0;
  for (int i = 0; i < 100; i++) {
    uint64_t a = rc_rng_next(&c1);
    assert_true(a == rc_rng_next(&c2));
    uint64_t b = rc_rng_next(&p1);
    assert_true(b == rc_rng_next(&p2));
    same_as_parent += a == b;
  }
  assert_int_equal(same_as_parent, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(same_seed_gives_same_stream),
      cmocka_unit_test(reseeding_restarts_the_stream_and_drops_the_cached_normal),
      cmocka_unit_test(different_seeds_give_different_streams),
      cmocka_unit_test(seed_zero_gives_a_working_generator),
      cmocka_unit_test(uniform_lies_in_unit_interval_with_mean_one_half),
      cmocka_unit_test(normal_has_the_requested_mean_and_standard_deviation),
      cmocka_unit_test(normal_with_zero_sd_returns_the_mean),
      cmocka_unit_test(below_stays_in_range_and_hits_every_value),
      cmocka_unit_test(split_child_is_reproducible_and_differs_from_parent),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
