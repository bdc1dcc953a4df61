/* Low-discrepancy prior sets (reconf/lowdisc.h): the Sobol sequence against
 * its definition, the balance of 2^m points per dimension and per pair,
 * Owen scrambling (in [0, 1), balanced, reproducible per seed), the normal
 * quantile, the mapped prior set (bounds, moments, clamp, prefix property)
 * and the simulation's setting. */
#include "unit.h"

#include <stdlib.h>
#include <string.h>

#include "reconf/lowdisc.h"
#include "reconf/simulation.h"
#include "system_fixture.h"

/* Dimension d's value m_k (1-based k, 1..16) computed from the primitive
 * polynomial x^s + c_1 x^(s-1) + ... + c_(s-1) x + 1 (c_j the bits of a,
 * c_1 first) as the definition writes it: m_k = 2 c_1 m_(k-1) ^ 4 c_2 m_(k-2)
 * ^ ... ^ 2^s m_(k-s) ^ m_(k-s). Rows of Joe and Kuo's table, written here
 * again so the library's copy is checked against an independent one. */
typedef struct {
  int s, a;
  unsigned m[3];
} test_row_t;

static const test_row_t test_rows[4] = {
    {0, 0, {0}},       /* dimension 1: m_k = 1 */
    {1, 0, {1}},       /* x + 1 */
    {2, 1, {1, 3}},    /* x^2 + x + 1 */
    {3, 1, {1, 3, 1}}, /* x^3 + x + 1 */
};

static void definition_m(const test_row_t *row, unsigned *m) {
  for (int k = 1; k <= 16; k++) {
    if (row->s == 0) {
      m[k] = 1;
    } else if (k <= row->s) {
      m[k] = row->m[k - 1];
    } else {
      unsigned x = m[k - row->s] ^ (m[k - row->s] << row->s);
      for (int j = 1; j < row->s; j++) {
        const unsigned c = ((unsigned)row->a >> (row->s - 1 - j)) & 1u;
        x ^= c * (m[k - j] << j);
      }
      m[k] = x;
    }
  }
}

/* Point n of the dimension: the XOR, over the bits k of n's Gray code, of
 * the binary fractions m_(k+1) / 2^(k+1). */
static double definition_point(const unsigned *m, unsigned n) {
  const unsigned gray = n ^ (n >> 1);
  unsigned x = 0;
  for (int k = 0; k < 16; k++) {
    if ((gray >> k) & 1u) {
      x ^= m[k + 1] << (16 - (k + 1));
    }
  }
  return (double)x / 65536.0;
}

static void first_points_follow_the_definition(void **state) {
  (void)state;
  rc_sobol_t sobol;
  assert_int_equal(rc_sobol_init(&sobol, 4, NULL), RC_OK);
  /* By hand from the rows above (the well-known start of the sequence). */
  const double by_hand[3][8] = {{0, 0.5, 0.75, 0.25, 0.375, 0.875, 0.625, 0.125},
                                {0, 0.5, 0.25, 0.75, 0.375, 0.875, 0.125, 0.625},
                                {0, 0.5, 0.25, 0.75, 0.625, 0.125, 0.875, 0.375}};
  for (size_t d = 0; d < 3; d++) {
    for (unsigned n = 0; n < 8; n++) {
      assert_true(rc_sobol_coordinate(&sobol, n, d) == by_hand[d][n]);
    }
  }
  for (size_t d = 0; d < 4; d++) {
    unsigned m[17];
    definition_m(&test_rows[d], m);
    for (unsigned n = 0; n < 4096; n++) {
      assert_true(rc_sobol_coordinate(&sobol, n, d) == definition_point(m, n));
    }
  }
}

/* Every 1/2^k interval of every dimension holds n / 2^k of the first n = 2^m
 * points, for k <= m. */
static void check_balance(const rc_sobol_t *sobol, unsigned m) {
  const uint32_t n = 1u << m;
  static unsigned count[1u << 10];
  for (size_t d = 0; d < sobol->dim; d++) {
    for (unsigned k = 0; k <= m; k++) {
      memset(count, 0, sizeof count);
      for (uint32_t i = 0; i < n; i++) {
        const uint32_t x = rc_sobol_digits(sobol, i, d);
        count[k ? x >> (32 - k) : 0]++;
      }
      for (uint32_t cell = 0; cell < (1u << k); cell++) {
        assert_int_equal(count[cell], n >> k);
      }
    }
  }
}

static void every_dimension_is_balanced_for_powers_of_two(void **state) {
  (void)state;
  rc_sobol_t plain, scrambled;
  rc_rng_t rng;
  rc_rng_seed(&rng, 3);
  assert_int_equal(rc_sobol_init(&plain, RC_SOBOL_MAX_DIM, NULL), RC_OK);
  assert_int_equal(rc_sobol_init(&scrambled, RC_SOBOL_MAX_DIM, &rng), RC_OK);
  for (unsigned m = 0; m <= 10; m += 2) {
    check_balance(&plain, m);
    check_balance(&scrambled, m);
  }
}

/* The first two dimensions form a (0, m, 2)-net: every box of 2^-a by
 * 2^-(m-a) holds exactly one of the first 2^m points, scrambled or not. */
static void first_two_dimensions_form_a_net(void **state) {
  (void)state;
  rc_rng_t rng;
  rc_rng_seed(&rng, 4);
  rc_sobol_t sets[2];
  assert_int_equal(rc_sobol_init(&sets[0], 2, NULL), RC_OK);
  assert_int_equal(rc_sobol_init(&sets[1], 2, &rng), RC_OK);
  const unsigned m = 8;
  static unsigned char hit[1u << 8];
  for (int s = 0; s < 2; s++) {
    for (unsigned a = 0; a <= m; a++) {
      memset(hit, 0, sizeof hit);
      for (uint32_t i = 0; i < (1u << m); i++) {
        const uint32_t x = rc_sobol_digits(&sets[s], i, 0), y = rc_sobol_digits(&sets[s], i, 1);
        const uint32_t bx = a ? x >> (32 - a) : 0, by = a < m ? y >> (32 - (m - a)) : 0;
        hit[(bx << (m - a)) | by]++;
      }
      for (unsigned b = 0; b < (1u << m); b++) {
        assert_int_equal(hit[b], 1);
      }
    }
  }
}

static void scrambling_is_reproducible_per_seed_and_stays_in_the_unit_interval(void **state) {
  (void)state;
  rc_rng_t r1, r2, r3;
  rc_rng_seed(&r1, 11);
  rc_rng_seed(&r2, 11);
  rc_rng_seed(&r3, 12);
  rc_sobol_t a, b, c, plain;
  assert_int_equal(rc_sobol_init(&a, 6, &r1), RC_OK);
  assert_int_equal(rc_sobol_init(&b, 6, &r2), RC_OK);
  assert_int_equal(rc_sobol_init(&c, 6, &r3), RC_OK);
  assert_int_equal(rc_sobol_init(&plain, 6, NULL), RC_OK);
  size_t differ_seed = 0, differ_plain = 0;
  double sum = 0.0;
  for (uint32_t i = 0; i < 1024; i++) {
    for (size_t d = 0; d < 6; d++) {
      const double x = rc_sobol_coordinate(&a, i, d);
      assert_true(x >= 0.0 && x < 1.0);
      assert_true(x == rc_sobol_coordinate(&b, i, d));
      differ_seed += x != rc_sobol_coordinate(&c, i, d);
      differ_plain += x != rc_sobol_coordinate(&plain, i, d);
      sum += x;
    }
  }
  assert_true(differ_seed > 6000 && differ_plain > 6000);
  /* Balanced points: the mean of 1024 is within one cell of 1/2. */
  assert_close(sum / 6144.0, 0.5, 0.0, 1.0 / 1024.0);
}

static void init_rejects_bad_dimensions(void **state) {
  (void)state;
  rc_sobol_t s;
  assert_int_equal(rc_sobol_init(&s, 0, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_sobol_init(&s, RC_SOBOL_MAX_DIM + 1, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_sobol_init(NULL, 2, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_sobol_init(&s, RC_SOBOL_MAX_DIM, NULL), RC_OK);
}

static double normal_cdf(double x) { return 0.5 * erfc(-x / sqrt(2.0)); }

static void normal_quantile_inverts_the_cdf(void **state) {
  (void)state;
  assert_true(rc_normal_quantile(0.5) == 0.0);
  assert_close(rc_normal_quantile(0.975), 1.959963984540054, 1e-13, 0.0);
  assert_close(rc_normal_quantile(0.025), -1.959963984540054, 1e-13, 0.0);
  const double ps[] = {1e-12, 2.3e-10, 1e-6, 0.001, 0.02, 0.02425, 0.1, 0.3, 0.6, 0.9, 0.99};
  for (size_t i = 0; i < sizeof ps / sizeof ps[0]; i++) {
    const double x = rc_normal_quantile(ps[i]);
    assert_close(normal_cdf(x), ps[i], 1e-12, 0.0);
    assert_close(rc_normal_quantile(1.0 - ps[i]), -x, 1e-4, 0.0); /* 1 - p rounds */
  }
  assert_true(isinf(rc_normal_quantile(0.0)) && rc_normal_quantile(0.0) < 0);
  assert_true(isinf(rc_normal_quantile(1.0)) && rc_normal_quantile(1.0) > 0);
  assert_true(isnan(rc_normal_quantile(-0.1)) && isnan(rc_normal_quantile(1.5)));
  assert_true(isnan(rc_normal_quantile(NAN)));
}

static void names_parse_both_ways(void **state) {
  (void)state;
  rc_particle_set_t k = RC_PARTICLE_SET_RANDOM;
  assert_int_equal(rc_particle_set_parse("sobol", &k), RC_OK);
  assert_int_equal(k, RC_PARTICLE_SET_SOBOL);
  assert_string_equal(rc_particle_set_name(k), "sobol");
  assert_string_equal(rc_particle_set_name(RC_PARTICLE_SET_RANDOM), "random");
  assert_int_equal(rc_particle_set_parse("halton", &k), RC_E_NOT_FOUND);
  assert_int_equal(k, RC_PARTICLE_SET_SOBOL);
  /* no name, or nowhere to put it: nothing found, nothing written */
  assert_int_equal(rc_particle_set_parse(NULL, &k), RC_E_NOT_FOUND);
  assert_int_equal(rc_particle_set_parse("random", NULL), RC_E_NOT_FOUND);
  assert_int_equal(k, RC_PARTICLE_SET_SOBOL);
  assert_null(rc_particle_set_name(RC_PARTICLE_SETS));
}

/* The prior of every parameter dimension, in dimension order. */
static void priors_by_dim(const rc_system_t *sys, rc_normal_prior_t *of) {
  for (size_t u = 0; u < sys->units; u++) {
    const rc_unit_t *unit = &sys->unit[u];
    of[unit->param_dim] = rc_system_prior(sys, u, 0);
    if (sys->group[unit->group].kind == &rc_kind_boost_leak) {
      of[unit->param_dim + 1] = rc_system_prior(sys, u, 1);
    }
  }
}

static void sobol_set_has_the_priors_moments_and_bounds(void **state) {
  (void)state;
  rc_system_t sys;
  fixture_three_gensets(&sys);
  ECC(sys.unit[4]).alpha_mean = 0.2, ECC(sys.unit[4]).alpha_sd = 0.01;
  enum { N = 1024 };
  fixture_set_t o;
  fixture_set(&o, &sys, N, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  assert_int_equal(rc_lowdisc_sample_prior(&o.set, N, &sys, RC_PARTICLE_SET_SOBOL, &rng), RC_OK);
  assert_int_equal(o.set.count, N);
  rc_normal_prior_t of[RC_MAX_PARAM_DIM];
  priors_by_dim(&sys, of);
  for (size_t d = 0; d < sys.param_dim; d++) {
    double sum = 0.0, ss = 0.0, lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < N; i++) {
      const double x = o.set.param[d][i];
      sum += x;
      ss += (x - of[d].mean) * (x - of[d].mean);
      lo = x < lo ? x : lo;
      hi = x > hi ? x : hi;
    }
    /* Stratified: far inside random sampling's standard error sd/32. */
    assert_close(sum / N, of[d].mean, 0.0, 0.01 * of[d].sd);
    assert_close(sqrt(ss / N), of[d].sd, 0.0, 0.02 * of[d].sd);
    /* u in [2^-33, 1 - 2^-33]: |z| <= 6.4; and at least one point per tail 1/N. */
    assert_true(lo >= of[d].mean - 6.4 * of[d].sd && hi <= of[d].mean + 6.4 * of[d].sd);
    assert_true(lo < of[d].mean - 2.5 * of[d].sd && hi > of[d].mean + 2.5 * of[d].sd);
  }
  for (size_t u = 0; u < sys.units; u++) {
    for (size_t i = 0; i < N; i++) {
      assert_true(o.set.state[sys.unit[u].state_dim][i] == rc_system_initial_state(&sys, u, 0));
      assert_true(o.set.weight[i] == 1.0 / N);
    }
  }
  fixture_set_free(&o);
}

static void sobol_set_clamps_at_zero_and_extends_with_the_same_seed(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  ECC(sys.unit[2]).alpha_mean = 0.0, ECC(sys.unit[2]).alpha_sd = 1.0; /* half below zero */
  fixture_set_t small, big;
  fixture_set(&small, &sys, 50, 0);
  fixture_set(&big, &sys, 512, 0);
  rc_rng_t r1, r2;
  rc_rng_seed(&r1, 9);
  rc_rng_seed(&r2, 9);
  assert_int_equal(rc_lowdisc_sample_prior(&small.set, 50, &sys, RC_PARTICLE_SET_SOBOL, &r1),
                   RC_OK);
  assert_int_equal(rc_lowdisc_sample_prior(&big.set, 512, &sys, RC_PARTICLE_SET_SOBOL, &r2),
                   RC_OK);
  const size_t d = sys.unit[2].param_dim;
  size_t zeros = 0;
  for (size_t i = 0; i < 512; i++) {
    assert_true(big.set.param[d][i] >= 0.0);
    zeros += big.set.param[d][i] == 0.0;
  }
  assert_int_equal(zeros, 256); /* exactly the balanced half with u < 1/2 */
  for (size_t i = 0; i < 50; i++) {
    for (size_t k = 0; k < sys.param_dim; k++) {
      assert_true(small.set.param[k][i] == big.set.param[k][i]);
    }
  }
  fixture_set_free(&small);
  fixture_set_free(&big);
}

static void random_kind_is_the_plain_prior_sample(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  fixture_set_t a, b;
  fixture_set(&a, &sys, 40, 0);
  fixture_set(&b, &sys, 40, 0);
  rc_rng_t r1, r2;
  rc_rng_seed(&r1, 2);
  rc_rng_seed(&r2, 2);
  assert_int_equal(rc_lowdisc_sample_prior(&a.set, 40, &sys, RC_PARTICLE_SET_RANDOM, &r1), RC_OK);
  assert_int_equal(rc_particles_sample_prior(&b.set, 40, &sys, &r2), RC_OK);
  assert_true(fixture_checksum(&a.set) == fixture_checksum(&b.set));
  fixture_set_free(&a);
  fixture_set_free(&b);
}

static void sobol_set_rejects_bad_requests(void **state) {
  (void)state;
  rc_system_t sys, other;
  rc_system_reference(&sys);
  fixture_three_gensets(&other);
  fixture_set_t o;
  fixture_set(&o, &sys, 10, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  const rc_particle_set_t s = RC_PARTICLE_SET_SOBOL;
  assert_int_equal(rc_lowdisc_sample_prior(&o.set, 11, &sys, s, &rng), RC_E_CAPACITY);
  assert_int_equal(rc_lowdisc_sample_prior(&o.set, 0, &sys, s, &rng), RC_E_INVALID_ARG);
  assert_int_equal(rc_lowdisc_sample_prior(&o.set, 5, NULL, s, &rng), RC_E_INVALID_ARG);
  assert_int_equal(rc_lowdisc_sample_prior(&o.set, 5, &sys, s, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_lowdisc_sample_prior(NULL, 5, &sys, s, &rng), RC_E_INVALID_ARG);
  assert_int_equal(rc_lowdisc_sample_prior(&o.set, 5, &other, s, &rng), RC_E_SIZE_MISMATCH);
  assert_int_equal(rc_lowdisc_sample_prior(&o.set, 5, &sys, RC_PARTICLE_SETS, &rng),
                   RC_E_INVALID_ARG);
  fixture_set_free(&o);
}

/* rc_sim_set_particle_set: the estimate rc_sim_start draws is the Sobol set
 * of the run's seed; random again gives the plain sample. */
static void simulation_draws_the_chosen_kind_of_estimate(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  rc_status_t st;
  rc_sim_t *sim = rc_sim_create(&sys, 30, RC_SIM_MONITOR_NONE, NULL, &st);
  assert_non_null(sim);
  fixture_set_t want;
  fixture_set(&want, &sys, 30, 0);
  const rc_particle_set_t kinds[2] = {RC_PARTICLE_SET_SOBOL, RC_PARTICLE_SET_RANDOM};
  for (int k = 0; k < 2; k++) {
    assert_int_equal(rc_sim_set_particle_set(sim, kinds[k]), RC_OK);
    assert_int_equal(rc_sim_start(sim, 7, NULL), RC_OK);
    rc_rng_t rng;
    rc_rng_seed(&rng, 7);
    assert_int_equal(rc_lowdisc_sample_prior(&want.set, 30, &sys, kinds[k], &rng), RC_OK);
    assert_true(fixture_checksum(rc_sim_estimate(sim)) == fixture_checksum(&want.set));
  }
  assert_int_equal(rc_sim_set_particle_set(sim, RC_PARTICLE_SETS), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_set_particle_set(NULL, RC_PARTICLE_SET_SOBOL), RC_E_INVALID_ARG);
  fixture_set_free(&want);
  rc_sim_destroy(sim);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(first_points_follow_the_definition),
      cmocka_unit_test(every_dimension_is_balanced_for_powers_of_two),
      cmocka_unit_test(first_two_dimensions_form_a_net),
      cmocka_unit_test(scrambling_is_reproducible_per_seed_and_stays_in_the_unit_interval),
      cmocka_unit_test(init_rejects_bad_dimensions),
      cmocka_unit_test(normal_quantile_inverts_the_cdf),
      cmocka_unit_test(names_parse_both_ways),
      cmocka_unit_test(sobol_set_has_the_priors_moments_and_bounds),
      cmocka_unit_test(sobol_set_clamps_at_zero_and_extends_with_the_same_seed),
      cmocka_unit_test(random_kind_is_the_plain_prior_sample),
      cmocka_unit_test(sobol_set_rejects_bad_requests),
      cmocka_unit_test(simulation_draws_the_chosen_kind_of_estimate),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
