/* Particle sets (reconf/particles.h): layout, copy, prior sampling (Eq. 21,
 * draws clamped at 0), quantiles and means. */
#include "unit.h"

#include <stdlib.h>
#include <string.h>

#include "reconf/particles.h"

#define ARRAYS (RC_STATE_DIM + RC_PARAM_DIM + 1)

typedef struct {
  unsigned char *mem;
  rc_particles_t set;
} owned_set_t;

static void make_set(owned_set_t *o, size_t capacity) {
  const size_t bytes = rc_particles_bytes(capacity);
  o->mem = malloc(bytes);
  assert_non_null(o->mem);
  assert_int_equal(rc_particles_init(&o->set, capacity, o->mem, bytes), RC_OK);
}

static double *array_at(rc_particles_t *s, int a) {
  if (a < RC_STATE_DIM) {
    return s->state[a];
  }
  if (a < RC_STATE_DIM + RC_PARAM_DIM) {
    return s->param[a - RC_STATE_DIM];
  }
  return s->weight;
}

static rc_priors_t reference_priors(void) {
  /* Eq. 21 as given on the reference page. */
  return (rc_priors_t){.c_p = {1.4e-12, 2e-13}, .c_n = {1.2e-8, 2e-9}, .alpha = {0.1, 3e-3}};
}

static const double initial_state[RC_STATE_DIM] = {0.0, 0.0, 2e-3, 1e-5};

static void init_aligns_every_array_to_64_bytes_inside_the_buffer(void **state) {
  (void)state;
  const size_t caps[] = {1, 3, 8, 100, 1001};
  for (size_t c = 0; c < sizeof caps / sizeof caps[0]; c++) {
    const size_t cap = caps[c];
    const size_t bytes = rc_particles_bytes(cap);
    assert_true(bytes >= ARRAYS * cap * sizeof(double));
    /* Exactly `bytes` bytes at every misalignment of the caller's buffer. */
    unsigned char *raw = malloc(bytes + 64);
    assert_non_null(raw);
    for (size_t shift = 0; shift < 64; shift += 8) {
      unsigned char *mem = raw + shift;
      rc_particles_t s;
      assert_int_equal(rc_particles_init(&s, cap, mem, bytes), RC_OK);
      assert_int_equal(s.count, 0);
      assert_int_equal(s.capacity, cap);
      for (int a = 0; a < ARRAYS; a++) {
        double *arr = array_at(&s, a);
        assert_int_equal((uintptr_t)arr % 64, 0);
        assert_true((unsigned char *)arr >= mem);
        assert_true((unsigned char *)(arr + cap) <= mem + bytes);
        /* No two arrays overlap. */
        for (int b = a + 1; b < ARRAYS; b++) {
          double *other = array_at(&s, b);
          assert_true(arr + cap <= other || other + cap <= arr);
        }
      }
      /* Fill every entry of every array (ASan sees any overflow). */
      for (int a = 0; a < ARRAYS; a++) {
        for (size_t i = 0; i < cap; i++) {
          array_at(&s, a)[i] = (double)(a * 1000 + (int)i);
        }
      }
      for (int a = 0; a < ARRAYS; a++) {
        for (size_t i = 0; i < cap; i++) {
          assert_true(array_at(&s, a)[i] == (double)(a * 1000 + (int)i));
        }
      }
    }
    free(raw);
  }
}

static void init_with_short_buffer_reports_no_memory(void **state) {
  (void)state;
  const size_t bytes = rc_particles_bytes(100);
  unsigned char *mem = malloc(bytes);
  assert_non_null(mem);
  rc_particles_t s;
  assert_int_equal(rc_particles_init(&s, 100, mem, bytes - 1), RC_E_NO_MEMORY);
  assert_int_equal(rc_particles_init(&s, 100, mem, 0), RC_E_NO_MEMORY);
  assert_int_equal(rc_particles_init(&s, 100, mem, 100 * sizeof(double)), RC_E_NO_MEMORY);
  assert_int_equal(rc_particles_init(&s, 100, mem, bytes), RC_OK);
  free(mem);
}

static void init_rejects_null_and_zero_capacity(void **state) {
  (void)state;
  unsigned char mem[4096];
  rc_particles_t s;
  assert_int_equal(rc_particles_init(NULL, 4, mem, sizeof mem), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_init(&s, 4, NULL, sizeof mem), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_init(&s, 0, mem, sizeof mem), RC_E_INVALID_ARG);
}

static void copy_duplicates_used_entries_of_every_array(void **state) {
  (void)state;
  owned_set_t src, dst;
  make_set(&src, 10);
  make_set(&dst, 20);
  src.set.count = 7;
  for (int a = 0; a < ARRAYS; a++) {
    for (size_t i = 0; i < 7; i++) {
      array_at(&src.set, a)[i] = 0.5 * a + 0.001 * (double)i;
    }
  }
  assert_int_equal(rc_particles_copy(&dst.set, &src.set), RC_OK);
  assert_int_equal(dst.set.count, 7);
  assert_int_equal(dst.set.capacity, 20);
  for (int a = 0; a < ARRAYS; a++) {
    assert_memory_equal(array_at(&dst.set, a), array_at(&src.set, a), 7 * sizeof(double));
    assert_ptr_not_equal(array_at(&dst.set, a), array_at(&src.set, a));
  }
  free(src.mem);
  free(dst.mem);
}

static void copy_into_too_small_set_reports_capacity(void **state) {
  (void)state;
  owned_set_t src, dst;
  make_set(&src, 10);
  make_set(&dst, 4);
  src.set.count = 5;
  assert_int_equal(rc_particles_copy(&dst.set, &src.set), RC_E_CAPACITY);
  assert_int_equal(dst.set.count, 0);
  src.set.count = 4; /* exactly fits */
  assert_int_equal(rc_particles_copy(&dst.set, &src.set), RC_OK);
  assert_int_equal(dst.set.count, 4);
  assert_int_equal(rc_particles_copy(NULL, &src.set), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_copy(&dst.set, NULL), RC_E_INVALID_ARG);
  free(src.mem);
  free(dst.mem);
}

/* Mean and (population) standard deviation of n values. */
static void moments(const double *x, size_t n, double *mean, double *sd) {
  double sum = 0.0;
  for (size_t i = 0; i < n; i++) {
    sum += x[i];
  }
  *mean = sum / (double)n;
  double ss = 0.0;
  for (size_t i = 0; i < n; i++) {
    ss += (x[i] - *mean) * (x[i] - *mean);
  }
  *sd = sqrt(ss / (double)n);
}

#define PRIOR_N 20000

static void prior_sample_matches_eq_21_means_and_deviations(void **state) {
  (void)state;
  owned_set_t o;
  make_set(&o, PRIOR_N);
  rc_priors_t pr = reference_priors();
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_particles_sample_prior(&o.set, PRIOR_N, initial_state, &pr, &rng), RC_OK);
  assert_int_equal(o.set.count, PRIOR_N);
  const rc_normal_prior_t *prior_of[RC_PARAM_DIM] = {&pr.c_p, &pr.c_n, &pr.c_p,
                                                     &pr.c_n, &pr.alpha, &pr.alpha};
  const double n = PRIOR_N;
  for (int d = 0; d < RC_PARAM_DIM; d++) {
    double mean, sd;
    moments(o.set.param[d], PRIOR_N, &mean, &sd);
    const rc_normal_prior_t *p = prior_of[d];
    /* 5 standard errors: sd/sqrt(n) for the mean, sd/sqrt(2n) for the sd. */
    assert_close(mean, p->mean, 0.0, 5.0 * p->sd / sqrt(n));
    assert_close(sd, p->sd, 0.0, 5.0 * p->sd / sqrt(2.0 * n));
    for (size_t i = 0; i < PRIOR_N; i++) {
      assert_true(o.set.param[d][i] >= 0.0);
    }
  }
  free(o.mem);
}

static void prior_sample_draws_each_unit_independently(void **state) {
  (void)state;
  owned_set_t o;
  make_set(&o, PRIOR_N);
  rc_priors_t pr = reference_priors();
  rc_rng_t rng;
  rc_rng_seed(&rng, 2);
  assert_int_equal(rc_particles_sample_prior(&o.set, PRIOR_N, initial_state, &pr, &rng), RC_OK);
  /* Sample correlation of every pair of parameter dimensions ~ 0 within
   * 5 / sqrt(n). */
  for (int a = 0; a < RC_PARAM_DIM; a++) {
    for (int b = a + 1; b < RC_PARAM_DIM; b++) {
      double ma, sa, mb, sb, cov = 0.0;
      moments(o.set.param[a], PRIOR_N, &ma, &sa);
      moments(o.set.param[b], PRIOR_N, &mb, &sb);
      for (size_t i = 0; i < PRIOR_N; i++) {
        cov += (o.set.param[a][i] - ma) * (o.set.param[b][i] - mb);
      }
      const double corr = cov / PRIOR_N / (sa * sb);
      assert_close(corr, 0.0, 0.0, 5.0 / sqrt((double)PRIOR_N));
    }
  }
  free(o.mem);
}

static void prior_sample_starts_at_initial_state_with_equal_weights(void **state) {
  (void)state;
  owned_set_t o;
  make_set(&o, 1000);
  rc_priors_t pr = reference_priors();
  rc_rng_t rng;
  rc_rng_seed(&rng, 3);
  assert_int_equal(rc_particles_sample_prior(&o.set, 999, initial_state, &pr, &rng), RC_OK);
  assert_int_equal(o.set.count, 999);
  double total = 0.0;
  for (size_t i = 0; i < 999; i++) {
    for (int d = 0; d < RC_STATE_DIM; d++) {
      assert_true(o.set.state[d][i] == initial_state[d]);
    }
    assert_close(o.set.weight[i], 1.0 / 999.0, 1e-15, 0.0);
    total += o.set.weight[i];
  }
  assert_close(total, 1.0, 1e-12, 0.0);
  free(o.mem);
}

static void prior_sample_clamps_negative_draws_to_zero(void **state) {
  (void)state;
  owned_set_t o;
  make_set(&o, PRIOR_N);
  /* Mean 0: half the draws are negative and must become exactly 0; the
   * clamped variable max(X, 0) has mean sd / sqrt(2 pi). */
  const double sd = 2.0;
  rc_priors_t pr = {.c_p = {0.0, sd}, .c_n = {0.0, sd}, .alpha = {0.0, sd}};
  rc_rng_t rng;
  rc_rng_seed(&rng, 4);
  assert_int_equal(rc_particles_sample_prior(&o.set, PRIOR_N, initial_state, &pr, &rng), RC_OK);
  const double clamped_mean = sd / sqrt(2.0 * UNIT_PI);
  /* Var max(X,0) = sd^2 (1/2 - 1/(2 pi)). */
  const double clamped_sd = sd * sqrt(0.5 - 1.0 / (2.0 * UNIT_PI));
  for (int d = 0; d < RC_PARAM_DIM; d++) {
    long zeros = 0;
    double sum = 0.0;
    for (size_t i = 0; i < PRIOR_N; i++) {
      const double x = o.set.param[d][i];
      assert_true(x >= 0.0);
      zeros += x == 0.0;
      sum += x;
    }
    assert_close((double)zeros / PRIOR_N, 0.5, 0.0, 5.0 * 0.5 / sqrt((double)PRIOR_N));
    assert_close(sum / PRIOR_N, clamped_mean, 0.0, 5.0 * clamped_sd / sqrt((double)PRIOR_N));
  }
  free(o.mem);
}

static void prior_sample_is_reproducible_per_seed(void **state) {
  (void)state;
  owned_set_t a, b, c;
  make_set(&a, 500);
  make_set(&b, 500);
  make_set(&c, 500);
  rc_priors_t pr = reference_priors();
  rc_rng_t ra, rb, rc;
  rc_rng_seed(&ra, 42);
  rc_rng_seed(&rb, 42);
  rc_rng_seed(&rc, 43);
  assert_int_equal(rc_particles_sample_prior(&a.set, 500, initial_state, &pr, &ra), RC_OK);
  assert_int_equal(rc_particles_sample_prior(&b.set, 500, initial_state, &pr, &rb), RC_OK);
  assert_int_equal(rc_particles_sample_prior(&c.set, 500, initial_state, &pr, &rc), RC_OK);
  for (int d = 0; d < RC_PARAM_DIM; d++) {
    assert_memory_equal(a.set.param[d], b.set.param[d], 500 * sizeof(double));
    size_t same = 0;
    for (size_t i = 0; i < 500; i++) {
      same += a.set.param[d][i] == c.set.param[d][i];
    }
    assert_int_equal(same, 0);
  }
  free(a.mem);
  free(b.mem);
  free(c.mem);
}

static void prior_sample_rejects_bad_count_and_null(void **state) {
  (void)state;
  owned_set_t o;
  make_set(&o, 10);
  rc_priors_t pr = reference_priors();
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  assert_int_equal(rc_particles_sample_prior(&o.set, 11, initial_state, &pr, &rng),
                   RC_E_CAPACITY);
  assert_int_equal(rc_particles_sample_prior(&o.set, 0, initial_state, &pr, &rng),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_sample_prior(&o.set, 5, NULL, &pr, &rng), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_sample_prior(&o.set, 5, initial_state, NULL, &rng),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_sample_prior(&o.set, 5, initial_state, &pr, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_sample_prior(NULL, 5, initial_state, &pr, &rng),
                   RC_E_INVALID_ARG);
  assert_int_equal(o.set.count, 0);
  free(o.mem);
}

static void fill_state(owned_set_t *o, rc_state_dim_t dim, const double *v, size_t n) {
  make_set(o, n);
  o->set.count = n;
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < RC_STATE_DIM; d++) {
      o->set.state[d][i] = -1.0;
    }
    o->set.state[dim][i] = v[i];
  }
  rc_particles_set_uniform_weights(&o->set);
}

static void quantile_interpolates_between_order_statistics(void **state) {
  (void)state;
  /* Unsorted 5 values: order statistics 1, 2, 3, 4, 5; h = q (n - 1). */
  const double v[] = {5.0, 1.0, 4.0, 2.0, 3.0};
  owned_set_t o;
  fill_state(&o, RC_L2, v, 5);
  double scratch[5];
  assert_true(rc_particles_state_quantile(&o.set, RC_L2, 0.0, scratch) == 1.0);
  assert_true(rc_particles_state_quantile(&o.set, RC_L2, 1.0, scratch) == 5.0);
  assert_true(rc_particles_state_quantile(&o.set, RC_L2, 0.5, scratch) == 3.0);
  assert_true(rc_particles_state_quantile(&o.set, RC_L2, 0.25, scratch) == 2.0);
  assert_close(rc_particles_state_quantile(&o.set, RC_L2, 0.1, scratch), 1.4, 1e-14, 0.0);
  assert_close(rc_particles_state_quantile(&o.set, RC_L2, 0.9, scratch), 4.6, 1e-14, 0.0);
  /* The set itself is not reordered. */
  assert_memory_equal(o.set.state[RC_L2], v, sizeof v);
  free(o.mem);

  const double w[] = {40.0, 10.0, 30.0, 20.0};
  fill_state(&o, RC_E1, w, 4);
  double s4[4];
  assert_close(rc_particles_state_quantile(&o.set, RC_E1, 0.5, s4), 25.0, 1e-14, 0.0);
  assert_close(rc_particles_state_quantile(&o.set, RC_E1, 0.95, s4), 38.5, 1e-14, 0.0);
  free(o.mem);

  const double one[] = {7.5};
  fill_state(&o, RC_E2, one, 1);
  double s1[1];
  assert_true(rc_particles_state_quantile(&o.set, RC_E2, 0.0, s1) == 7.5);
  assert_true(rc_particles_state_quantile(&o.set, RC_E2, 0.7, s1) == 7.5);
  assert_true(rc_particles_state_quantile(&o.set, RC_E2, 1.0, s1) == 7.5);
  o.set.count = 0;
  assert_true(isnan(rc_particles_state_quantile(&o.set, RC_E2, 0.5, s1)));
  free(o.mem);
}

static void mean_uses_the_weights(void **state) {
  (void)state;
  const double v[] = {1.0, 2.0, 3.0, 4.0};
  owned_set_t o;
  fill_state(&o, RC_L1, v, 4);
  assert_close(rc_particles_state_mean(&o.set, RC_L1), 2.5, 1e-15, 0.0);
  const double w[] = {0.1, 0.2, 0.3, 0.4};
  memcpy(o.set.weight, w, sizeof w);
  /* 0.1 + 0.4 + 0.9 + 1.6 = 3.0 */
  assert_close(rc_particles_state_mean(&o.set, RC_L1), 3.0, 1e-15, 0.0);
  rc_particles_set_uniform_weights(&o.set);
  for (size_t i = 0; i < 4; i++) {
    assert_true(o.set.weight[i] == 0.25);
  }
  free(o.mem);
}

/* A set whose particle i carries the value i in every array. */
static void numbered_set(owned_set_t *o, size_t n) {
  make_set(o, n);
  o->set.count = n;
  for (int a = 0; a < ARRAYS - 1; a++) {
    for (size_t i = 0; i < n; i++) {
      array_at(&o->set, a)[i] = (double)i;
    }
  }
  rc_particles_set_uniform_weights(&o->set);
}

static void resample_of_equal_weights_keeps_every_particle_once(void **state) {
  (void)state;
  owned_set_t src, dst;
  numbered_set(&src, 10);
  make_set(&dst, 10);
  rc_rng_t rng;
  rc_rng_seed(&rng, 3);
  size_t picked[10];
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 10, &rng, picked), RC_OK);
  assert_int_equal(dst.set.count, 10);
  for (size_t k = 0; k < 10; k++) {
    assert_int_equal(picked[k], k);
    for (int a = 0; a < ARRAYS - 1; a++) {
      assert_true(array_at(&dst.set, a)[k] == (double)k);
    }
    assert_true(dst.set.weight[k] == 0.1);
  }
  free(src.mem);
  free(dst.mem);
}

static void resample_follows_the_weights(void **state) {
  (void)state;
  owned_set_t src, dst;
  numbered_set(&src, 4);
  make_set(&dst, 1000);
  const double w[4] = {0.5, 0.0, 0.25, 0.25};
  memcpy(src.set.weight, w, sizeof w);
  rc_rng_t rng;
  rc_rng_seed(&rng, 8);
  size_t picked[1000];
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 1000, &rng, picked), RC_OK);
  size_t counts[4] = {0};
  for (size_t k = 0; k < 1000; k++) {
    counts[picked[k]]++;
    assert_true(dst.set.state[RC_L1][k] == (double)picked[k]);
  }
  /* systematic resampling is exact to one particle per source */
  assert_true(counts[0] >= 499 && counts[0] <= 501);
  assert_int_equal(counts[1], 0);
  assert_true(counts[2] >= 249 && counts[2] <= 251);
  assert_true(counts[3] >= 249 && counts[3] <= 251);
  free(src.mem);
  free(dst.mem);
}

static void resample_rejects_bad_requests(void **state) {
  (void)state;
  owned_set_t src, dst;
  numbered_set(&src, 4);
  make_set(&dst, 3);
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 4, &rng, NULL), RC_E_CAPACITY);
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 0, &rng, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_resample(&src.set, &src.set, 2, &rng, NULL), RC_E_INVALID_ARG);
  memset(src.set.weight, 0, 4 * sizeof(double));
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 2, &rng, NULL), RC_E_INVALID_ARG);
  free(src.mem);
  free(dst.mem);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(init_aligns_every_array_to_64_bytes_inside_the_buffer),
      cmocka_unit_test(init_with_short_buffer_reports_no_memory),
      cmocka_unit_test(init_rejects_null_and_zero_capacity),
      cmocka_unit_test(copy_duplicates_used_entries_of_every_array),
      cmocka_unit_test(copy_into_too_small_set_reports_capacity),
      cmocka_unit_test(prior_sample_matches_eq_21_means_and_deviations),
      cmocka_unit_test(prior_sample_draws_each_unit_independently),
      cmocka_unit_test(prior_sample_starts_at_initial_state_with_equal_weights),
      cmocka_unit_test(prior_sample_clamps_negative_draws_to_zero),
      cmocka_unit_test(prior_sample_is_reproducible_per_seed),
      cmocka_unit_test(prior_sample_rejects_bad_count_and_null),
      cmocka_unit_test(quantile_interpolates_between_order_statistics),
      cmocka_unit_test(mean_uses_the_weights),
      cmocka_unit_test(resample_of_equal_weights_keeps_every_particle_once),
      cmocka_unit_test(resample_follows_the_weights),
      cmocka_unit_test(resample_rejects_bad_requests),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
