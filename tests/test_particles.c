/* Particle sets (reconf/particles.h): layout by the system's dimensions,
 * copy, prior sampling from every unit's own prior (Eq. 21, draws clamped at
 * 0, particle by particle in dimension order), quantiles, means and
 * resampling. */
#include "unit.h"

#include <stdlib.h>
#include <string.h>

#include "reconf/particles.h"
#include "system_fixture.h"

/* Arrays of a set of `sys`'s dimensions: states, parameters, weights. */
static size_t arrays_of(const rc_system_t *sys) { return sys->state_dim + sys->param_dim + 1; }

typedef struct {
  unsigned char *mem;
  rc_particles_t set;
} owned_set_t;

static rc_system_t reference(void) {
  rc_system_t sys;
  rc_system_reference(&sys);
  return sys;
}

static void make_set_of(owned_set_t *o, const rc_system_t *sys, size_t capacity) {
  const size_t bytes = rc_particles_bytes(sys, capacity);
  o->mem = malloc(bytes);
  assert_non_null(o->mem);
  assert_int_equal(rc_particles_init(&o->set, sys, capacity, o->mem, bytes), RC_OK);
}

/* A set of the reference's dimensions (4 states, 6 parameters). */
static void make_set(owned_set_t *o, size_t capacity) {
  const rc_system_t sys = reference();
  make_set_of(o, &sys, capacity);
}

static double *array_at(const rc_particles_t *s, size_t a) {
  if (a < s->state_dim) {
    return s->state[a];
  }
  if (a < s->state_dim + s->param_dim) {
    return s->param[a - s->state_dim];
  }
  return s->weight;
}

/* The reference's state dimensions, in unit order. */
enum { L1, L2, E1, E2 };

/* The three-genset system with G3 given a prior and initial leak of its own. */
static rc_system_t three_gensets(void) {
  rc_system_t sys;
  fixture_three_gensets(&sys);
  BOOST(sys.unit[2]).c_p_mean = 2.8e-12, BOOST(sys.unit[2]).c_p_sd = 1e-13;
  BOOST(sys.unit[2]).c_n_mean = 0.6e-8, BOOST(sys.unit[2]).c_n_sd = 3e-9;
  BOOST(sys.unit[2]).leak_area_m2 = 1e-3;
  ECC(sys.unit[4]).alpha_mean = 0.2, ECC(sys.unit[4]).alpha_sd = 0.01; /* M2's alpha */
  return sys;
}

/* The prior of every parameter dimension, from the units. */
static void priors_by_dim(const rc_system_t *sys, rc_normal_prior_t *of) {
  for (size_t u = 0; u < sys->units; u++) {
    const rc_unit_t *unit = &sys->unit[u];
    of[unit->param_dim] = rc_system_prior(sys, u, 0);
    if (sys->group[unit->group].kind == &rc_kind_boost_leak) {
      of[unit->param_dim + 1] = rc_system_prior(sys, u, 1);
    }
  }
}

static void dimensions_follow_the_system(void **state) {
  (void)state;
  rc_system_t sys = reference();
  assert_int_equal(sys.state_dim, 4);
  assert_int_equal(sys.param_dim, 6);
  owned_set_t o;
  make_set_of(&o, &sys, 3);
  assert_int_equal(o.set.state_dim, 4);
  assert_int_equal(o.set.param_dim, 6);
  free(o.mem);
  sys = three_gensets();
  assert_int_equal(sys.state_dim, 5);
  assert_int_equal(sys.param_dim, 8);
  make_set_of(&o, &sys, 3);
  assert_int_equal(o.set.state_dim, 5);
  assert_int_equal(o.set.param_dim, 8);
  free(o.mem);
  /* Each unit: one state (its index), parameters in unit order. */
  size_t param = 0;
  for (size_t u = 0; u < sys.units; u++) {
    assert_int_equal(sys.unit[u].state_dim, u);
    assert_int_equal(sys.unit[u].param_dim, param);
    param += sys.group[sys.unit[u].group].kind == &rc_kind_boost_leak ? 2 : 1;
  }
  assert_int_equal(param, 8);
}

static void init_aligns_every_array_to_64_bytes_inside_the_buffer(void **state) {
  (void)state;
  const rc_system_t systems[2] = {reference(), three_gensets()};
  const size_t caps[] = {1, 3, 8, 100, 1001};
  for (size_t k = 0; k < 2; k++) {
    const rc_system_t *sys = &systems[k];
    const size_t arrays = arrays_of(sys);
    for (size_t c = 0; c < sizeof caps / sizeof caps[0]; c++) {
      const size_t cap = caps[c];
      const size_t bytes = rc_particles_bytes(sys, cap);
      assert_true(bytes >= arrays * cap * sizeof(double));
      /* Exactly `bytes` bytes at every misalignment of the caller's buffer. */
      unsigned char *raw = malloc(bytes + 64);
      assert_non_null(raw);
      for (size_t shift = 0; shift < 64; shift += 8) {
        unsigned char *mem = raw + shift;
        rc_particles_t s;
        assert_int_equal(rc_particles_init(&s, sys, cap, mem, bytes), RC_OK);
        assert_int_equal(s.count, 0);
        assert_int_equal(s.capacity, cap);
        for (size_t a = 0; a < arrays; a++) {
          double *arr = array_at(&s, a);
          assert_int_equal((uintptr_t)arr % 64, 0);
          assert_true((unsigned char *)arr >= mem);
          assert_true((unsigned char *)(arr + cap) <= mem + bytes);
          /* No two arrays overlap. */
          for (size_t b = a + 1; b < arrays; b++) {
            double *other = array_at(&s, b);
            assert_true(arr + cap <= other || other + cap <= arr);
          }
        }
        /* Fill every entry of every array (ASan sees any overflow). */
        for (size_t a = 0; a < arrays; a++) {
          for (size_t i = 0; i < cap; i++) {
            array_at(&s, a)[i] = (double)(a * 1000 + i);
          }
        }
        for (size_t a = 0; a < arrays; a++) {
          for (size_t i = 0; i < cap; i++) {
            assert_true(array_at(&s, a)[i] == (double)(a * 1000 + i));
          }
        }
      }
      free(raw);
    }
  }
  /* More dimensions need more memory. */
  assert_true(rc_particles_bytes(&systems[1], 100) > rc_particles_bytes(&systems[0], 100));
}

static void init_with_short_buffer_reports_no_memory(void **state) {
  (void)state;
  const rc_system_t sys = reference();
  const size_t bytes = rc_particles_bytes(&sys, 100);
  unsigned char *mem = malloc(bytes);
  assert_non_null(mem);
  rc_particles_t s;
  assert_int_equal(rc_particles_init(&s, &sys, 100, mem, bytes - 1), RC_E_NO_MEMORY);
  assert_int_equal(rc_particles_init(&s, &sys, 100, mem, 0), RC_E_NO_MEMORY);
  assert_int_equal(rc_particles_init(&s, &sys, 100, mem, 100 * sizeof(double)), RC_E_NO_MEMORY);
  assert_int_equal(rc_particles_init(&s, &sys, 100, mem, bytes), RC_OK);
  /* The reference's bytes are too few for five units. */
  const rc_system_t big = three_gensets();
  assert_int_equal(rc_particles_init(&s, &big, 100, mem, bytes), RC_E_NO_MEMORY);
  free(mem);
}

static void init_rejects_null_and_zero_capacity(void **state) {
  (void)state;
  const rc_system_t sys = reference();
  unsigned char mem[4096];
  rc_particles_t s;
  assert_int_equal(rc_particles_init(NULL, &sys, 4, mem, sizeof mem), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_init(&s, NULL, 4, mem, sizeof mem), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_init(&s, &sys, 4, NULL, sizeof mem), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_init(&s, &sys, 0, mem, sizeof mem), RC_E_INVALID_ARG);
}

static void copy_duplicates_used_entries_of_every_array(void **state) {
  (void)state;
  const rc_system_t sys = three_gensets();
  const size_t arrays = arrays_of(&sys);
  owned_set_t src, dst;
  make_set_of(&src, &sys, 10);
  make_set_of(&dst, &sys, 20);
  src.set.count = 7;
  for (size_t a = 0; a < arrays; a++) {
    for (size_t i = 0; i < 7; i++) {
      array_at(&src.set, a)[i] = 0.5 * (double)a + 0.001 * (double)i;
    }
  }
  assert_int_equal(rc_particles_copy(&dst.set, &src.set), RC_OK);
  assert_int_equal(dst.set.count, 7);
  assert_int_equal(dst.set.capacity, 20);
  for (size_t a = 0; a < arrays; a++) {
    assert_memory_equal(array_at(&dst.set, a), array_at(&src.set, a), 7 * sizeof(double));
    assert_ptr_not_equal(array_at(&dst.set, a), array_at(&src.set, a));
  }
  free(src.mem);
  free(dst.mem);
}

static void copy_into_too_small_or_other_shaped_set_is_refused(void **state) {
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
  /* Another system's dimensions. */
  const rc_system_t big = three_gensets();
  owned_set_t other;
  make_set_of(&other, &big, 10);
  assert_int_equal(rc_particles_copy(&other.set, &src.set), RC_E_SIZE_MISMATCH);
  assert_int_equal(other.set.count, 0);
  free(src.mem);
  free(dst.mem);
  free(other.mem);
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

static void check_prior_moments(const rc_system_t *sys, uint64_t seed) {
  owned_set_t o;
  make_set_of(&o, sys, PRIOR_N);
  rc_rng_t rng;
  rc_rng_seed(&rng, seed);
  assert_int_equal(rc_particles_sample_prior(&o.set, PRIOR_N, sys, &rng), RC_OK);
  assert_int_equal(o.set.count, PRIOR_N);
  rc_normal_prior_t prior_of[RC_MAX_PARAM_DIM];
  priors_by_dim(sys, prior_of);
  const double n = PRIOR_N;
  for (size_t d = 0; d < sys->param_dim; d++) {
    double mean, sd;
    moments(o.set.param[d], PRIOR_N, &mean, &sd);
    const rc_normal_prior_t *p = &prior_of[d];
    /* 5 standard errors: sd/sqrt(n) for the mean, sd/sqrt(2n) for the sd. */
    assert_close(mean, p->mean, 0.0, 5.0 * p->sd / sqrt(n));
    assert_close(sd, p->sd, 0.0, 5.0 * p->sd / sqrt(2.0 * n));
    for (size_t i = 0; i < PRIOR_N; i++) {
      assert_true(o.set.param[d][i] >= 0.0);
    }
  }
  free(o.mem);
}

static void prior_sample_matches_every_units_prior(void **state) {
  (void)state;
  const rc_system_t ref = reference();
  /* Eq. 21 as given on the reference page, shared by both units of a kind. */
  const rc_normal_prior_t page[6] = {{1.4e-12, 2e-13}, {1.2e-8, 2e-9}, {1.4e-12, 2e-13},
                                     {1.2e-8, 2e-9},   {0.1, 3e-3},    {0.1, 3e-3}};
  rc_normal_prior_t of[RC_MAX_PARAM_DIM];
  priors_by_dim(&ref, of);
  for (size_t d = 0; d < 6; d++) {
    assert_true(of[d].mean == page[d].mean && of[d].sd == page[d].sd);
  }
  check_prior_moments(&ref, 1);
  const rc_system_t gensets = three_gensets();
  check_prior_moments(&gensets, 6);
}

static void prior_sample_draws_each_unit_independently(void **state) {
  (void)state;
  const rc_system_t sys = three_gensets();
  owned_set_t o;
  make_set_of(&o, &sys, PRIOR_N);
  rc_rng_t rng;
  rc_rng_seed(&rng, 2);
  assert_int_equal(rc_particles_sample_prior(&o.set, PRIOR_N, &sys, &rng), RC_OK);
  /* Sample correlation of every pair of parameter dimensions ~ 0 within
   * 5 / sqrt(n). */
  for (size_t a = 0; a < sys.param_dim; a++) {
    for (size_t b = a + 1; b < sys.param_dim; b++) {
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

/* Particle by particle, in dimension order, one normal draw per parameter
 * clamped at 0: on the reference exactly E1.C_P, E1.C_N, E2.C_P, E2.C_N,
 * M1.alpha, M2.alpha from the page's priors (today's draws, bit for bit). */
static void prior_sample_draws_particle_by_particle_in_dimension_order(void **state) {
  (void)state;
  const rc_system_t systems[2] = {reference(), three_gensets()};
  for (size_t k = 0; k < 2; k++) {
    const rc_system_t *sys = &systems[k];
    rc_normal_prior_t of[RC_MAX_PARAM_DIM];
    priors_by_dim(sys, of);
    if (k == 0) {
      const rc_normal_prior_t page[6] = {{1.4e-12, 2e-13}, {1.2e-8, 2e-9}, {1.4e-12, 2e-13},
                                         {1.2e-8, 2e-9},   {0.1, 3e-3},    {0.1, 3e-3}};
      memcpy(of, page, sizeof page);
    }
    owned_set_t o;
    make_set_of(&o, sys, 50);
    rc_rng_t rng, mirror;
    rc_rng_seed(&rng, 77);
    rc_rng_seed(&mirror, 77);
    assert_int_equal(rc_particles_sample_prior(&o.set, 50, sys, &rng), RC_OK);
    for (size_t i = 0; i < 50; i++) {
      for (size_t d = 0; d < sys->param_dim; d++) {
        const double x = rc_rng_normal(&mirror, of[d].mean, of[d].sd);
        assert_true(o.set.param[d][i] == (x > 0.0 ? x : 0.0));
      }
    }
    assert_true(rc_rng_uniform(&rng) == rc_rng_uniform(&mirror));
    /* A larger set with the same seed extends the smaller one. */
    owned_set_t big;
    make_set_of(&big, sys, 80);
    rc_rng_seed(&rng, 77);
    assert_int_equal(rc_particles_sample_prior(&big.set, 80, sys, &rng), RC_OK);
    for (size_t d = 0; d < sys->param_dim; d++) {
      assert_memory_equal(big.set.param[d], o.set.param[d], 50 * sizeof(double));
    }
    free(o.mem);
    free(big.mem);
  }
}

static void prior_sample_starts_at_initial_state_with_equal_weights(void **state) {
  (void)state;
  const rc_system_t systems[2] = {reference(), three_gensets()};
  for (size_t k = 0; k < 2; k++) {
    const rc_system_t *sys = &systems[k];
    owned_set_t o;
    make_set_of(&o, sys, 1000);
    rc_rng_t rng;
    rc_rng_seed(&rng, 3);
    assert_int_equal(rc_particles_sample_prior(&o.set, 999, sys, &rng), RC_OK);
    assert_int_equal(o.set.count, 999);
    double total = 0.0;
    for (size_t i = 0; i < 999; i++) {
      for (size_t u = 0; u < sys->units; u++) {
        assert_true(o.set.state[sys->unit[u].state_dim][i] == rc_system_initial_state(sys, u, 0));
      }
      assert_close(o.set.weight[i], 1.0 / 999.0, 1e-15, 0.0);
      total += o.set.weight[i];
    }
    assert_close(total, 1.0, 1e-12, 0.0);
    free(o.mem);
  }
  /* Eq. 19 on the reference: no leaks, e1 = 2e-3, e2 = 1e-5. */
  const double eq19[4] = {0.0, 0.0, 2e-3, 1e-5};
  for (size_t u = 0; u < 4; u++) {
    assert_true(rc_system_initial_state(&systems[0], u, 0) == eq19[u]);
  }
  assert_true(rc_system_initial_state(&systems[1], 2, 0) == 1e-3);
}

static void prior_sample_clamps_negative_draws_to_zero(void **state) {
  (void)state;
  /* Mean 0: half the draws are negative and must become exactly 0; the
   * clamped variable max(X, 0) has mean sd / sqrt(2 pi). */
  const double sd = 2.0;
  rc_system_t sys = three_gensets();
  for (size_t u = 0; u < sys.units; u++) {
    const rc_kind_t *kind = rc_system_unit_kind(&sys, u);
    for (size_t k = 0; k < kind->params; k++) {
      rc_kind_set_value(&sys.unit[u].model, kind->param[k].mean_offset, 0.0);
      rc_kind_set_value(&sys.unit[u].model, kind->param[k].sd_offset, sd);
    }
  }
  owned_set_t o;
  make_set_of(&o, &sys, PRIOR_N);
  rc_rng_t rng;
  rc_rng_seed(&rng, 4);
  assert_int_equal(rc_particles_sample_prior(&o.set, PRIOR_N, &sys, &rng), RC_OK);
  const double clamped_mean = sd / sqrt(2.0 * UNIT_PI);
  /* Var max(X,0) = sd^2 (1/2 - 1/(2 pi)). */
  const double clamped_sd = sd * sqrt(0.5 - 1.0 / (2.0 * UNIT_PI));
  for (size_t d = 0; d < sys.param_dim; d++) {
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
  const rc_system_t sys = reference();
  owned_set_t a, b, c;
  make_set(&a, 500);
  make_set(&b, 500);
  make_set(&c, 500);
  rc_rng_t ra, rb, rc;
  rc_rng_seed(&ra, 42);
  rc_rng_seed(&rb, 42);
  rc_rng_seed(&rc, 43);
  assert_int_equal(rc_particles_sample_prior(&a.set, 500, &sys, &ra), RC_OK);
  assert_int_equal(rc_particles_sample_prior(&b.set, 500, &sys, &rb), RC_OK);
  assert_int_equal(rc_particles_sample_prior(&c.set, 500, &sys, &rc), RC_OK);
  for (size_t d = 0; d < sys.param_dim; d++) {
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
  const rc_system_t sys = reference();
  owned_set_t o;
  make_set(&o, 10);
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  assert_int_equal(rc_particles_sample_prior(&o.set, 11, &sys, &rng), RC_E_CAPACITY);
  assert_int_equal(rc_particles_sample_prior(&o.set, 0, &sys, &rng), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_sample_prior(&o.set, 5, NULL, &rng), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_sample_prior(&o.set, 5, &sys, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_sample_prior(NULL, 5, &sys, &rng), RC_E_INVALID_ARG);
  /* a set laid out for another system: one dimension more of states, or of parameters */
  o.set.state_dim++;
  assert_int_equal(rc_particles_sample_prior(&o.set, 5, &sys, &rng), RC_E_SIZE_MISMATCH);
  o.set.state_dim--;
  o.set.param_dim++;
  assert_int_equal(rc_particles_sample_prior(&o.set, 5, &sys, &rng), RC_E_SIZE_MISMATCH);
  o.set.param_dim--;
  assert_int_equal(o.set.count, 0);
  free(o.mem);
}

static void fill_state(owned_set_t *o, size_t dim, const double *v, size_t n) {
  make_set(o, n);
  o->set.count = n;
  for (size_t i = 0; i < n; i++) {
    for (size_t d = 0; d < o->set.state_dim; d++) {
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
  fill_state(&o, L2, v, 5);
  double scratch[5];
  assert_true(rc_particles_state_quantile(&o.set, L2, 0.0, scratch) == 1.0);
  assert_true(rc_particles_state_quantile(&o.set, L2, 1.0, scratch) == 5.0);
  assert_true(rc_particles_state_quantile(&o.set, L2, 0.5, scratch) == 3.0);
  assert_true(rc_particles_state_quantile(&o.set, L2, 0.25, scratch) == 2.0);
  assert_close(rc_particles_state_quantile(&o.set, L2, 0.1, scratch), 1.4, 1e-14, 0.0);
  assert_close(rc_particles_state_quantile(&o.set, L2, 0.9, scratch), 4.6, 1e-14, 0.0);
  /* The set itself is not reordered. */
  assert_memory_equal(o.set.state[L2], v, sizeof v);
  free(o.mem);

  const double w[] = {40.0, 10.0, 30.0, 20.0};
  fill_state(&o, E1, w, 4);
  double s4[4];
  assert_close(rc_particles_state_quantile(&o.set, E1, 0.5, s4), 25.0, 1e-14, 0.0);
  assert_close(rc_particles_state_quantile(&o.set, E1, 0.95, s4), 38.5, 1e-14, 0.0);
  free(o.mem);

  const double one[] = {7.5};
  fill_state(&o, E2, one, 1);
  double s1[1];
  assert_true(rc_particles_state_quantile(&o.set, E2, 0.0, s1) == 7.5);
  assert_true(rc_particles_state_quantile(&o.set, E2, 0.7, s1) == 7.5);
  assert_true(rc_particles_state_quantile(&o.set, E2, 1.0, s1) == 7.5);
  o.set.count = 0;
  assert_true(isnan(rc_particles_state_quantile(&o.set, E2, 0.5, s1)));
  free(o.mem);
}

static void mean_uses_the_weights(void **state) {
  (void)state;
  const double v[] = {1.0, 2.0, 3.0, 4.0};
  owned_set_t o;
  fill_state(&o, L1, v, 4);
  assert_close(rc_particles_state_mean(&o.set, L1), 2.5, 1e-15, 0.0);
  const double w[] = {0.1, 0.2, 0.3, 0.4};
  memcpy(o.set.weight, w, sizeof w);
  /* 0.1 + 0.4 + 0.9 + 1.6 = 3.0 */
  assert_close(rc_particles_state_mean(&o.set, L1), 3.0, 1e-15, 0.0);
  rc_particles_set_uniform_weights(&o.set);
  for (size_t i = 0; i < 4; i++) {
    assert_true(o.set.weight[i] == 0.25);
  }
  /* Parameters the same way. */
  const double p[] = {2.0, 4.0, 6.0, 8.0};
  memcpy(o.set.param[5], p, sizeof p);
  assert_close(rc_particles_param_mean(&o.set, 5), 5.0, 1e-15, 0.0);
  memcpy(o.set.weight, w, sizeof w);
  assert_close(rc_particles_param_mean(&o.set, 5), 6.0, 1e-15, 0.0);
  free(o.mem);
}

/* A set whose particle i carries the value i in every array. */
static void numbered_set_of(owned_set_t *o, const rc_system_t *sys, size_t n) {
  make_set_of(o, sys, n);
  o->set.count = n;
  for (size_t a = 0; a < o->set.state_dim + o->set.param_dim; a++) {
    for (size_t i = 0; i < n; i++) {
      array_at(&o->set, a)[i] = (double)i;
    }
  }
  rc_particles_set_uniform_weights(&o->set);
}

static void numbered_set(owned_set_t *o, size_t n) {
  const rc_system_t sys = reference();
  numbered_set_of(o, &sys, n);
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
    for (size_t a = 0; a < dst.set.state_dim + dst.set.param_dim; a++) {
      assert_true(array_at(&dst.set, a)[k] == (double)k);
    }
    assert_true(dst.set.weight[k] == 0.1);
  }
  /* without the picked indices: the same draw, the same particles */
  rc_rng_seed(&rng, 3);
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 10, &rng, NULL), RC_OK);
  for (size_t k = 0; k < 10; k++) {
    assert_true(array_at(&dst.set, 0)[k] == (double)k);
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
    assert_true(dst.set.state[L1][k] == (double)picked[k]);
  }
  /* systematic resampling is exact to one particle per source */
  assert_true(counts[0] >= 499 && counts[0] <= 501);
  assert_int_equal(counts[1], 0);
  assert_true(counts[2] >= 249 && counts[2] <= 251);
  assert_true(counts[3] >= 249 && counts[3] <= 251);
  free(src.mem);
  free(dst.mem);
}

/* Every state and parameter of a five-unit system moves with its particle. */
static void resample_carries_every_dimension_of_a_larger_system(void **state) {
  (void)state;
  const rc_system_t sys = three_gensets();
  owned_set_t src, dst;
  numbered_set_of(&src, &sys, 6);
  make_set_of(&dst, &sys, 12);
  const double w[6] = {0.0, 0.5, 0.0, 0.0, 0.5, 0.0};
  memcpy(src.set.weight, w, sizeof w);
  rc_rng_t rng;
  rc_rng_seed(&rng, 13);
  size_t picked[12];
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 12, &rng, picked), RC_OK);
  size_t ones = 0;
  for (size_t k = 0; k < 12; k++) {
    assert_true(picked[k] == 1 || picked[k] == 4);
    ones += picked[k] == 1;
    for (size_t a = 0; a < sys.state_dim + sys.param_dim; a++) {
      assert_true(array_at(&dst.set, a)[k] == (double)picked[k]);
    }
  }
  assert_int_equal(ones, 6);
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

/* Values from outside: finite and >= 0, the first bad entry named with its
 * row and unit. */
static void outside_values_must_be_finite_and_not_negative(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  double a[3] = {0.0, 1e-3, 2.0}, b[3] = {1.0, 2.0, 3.0};
  double *rows[2] = {a, b};
  char why[160] = "";
  assert_int_equal(rc_particles_check_rows(&sys, 1, rows, 2, 3, why, sizeof why), RC_OK);
  b[1] = -1.0;
  assert_int_equal(rc_particles_check_rows(&sys, 1, rows, 2, 3, why, sizeof why),
                   RC_E_INVALID_ARG);
  assert_string_equal(why, "states[1][1] (E2 leak_area_m2) = -1: must be >= 0");
  b[1] = NAN;
  assert_int_equal(rc_particles_check_rows(&sys, 0, rows, 2, 3, why, sizeof why),
                   RC_E_INVALID_ARG);
  assert_string_equal(why, "params[1][1] (E1 c_n): NaN or infinity");
  assert_int_equal(rc_particles_check_values("weights", "particle weights", NULL, 1, why,
                                             sizeof why),
                   RC_E_INVALID_ARG);
  assert_string_equal(why, "weights (particle weights): missing");
  char label[48];
  assert_string_equal(rc_system_dim_label(&sys, 0, 4, label, sizeof label), "M1 alpha");
  assert_string_equal(rc_system_dim_label(&sys, 1, 4, label, sizeof label), "?");
}

/* The refusals the other tests leave out: dimensions past the largest, a
 * capacity no buffer could hold, sets of other shapes, no generator; a
 * reason asked for with no buffer is still a refusal. */
static void init_and_resample_refuse_impossible_shapes(void **state) {
  (void)state;
  rc_particles_t set;
  double mem[64];
  assert_int_equal(rc_particles_init_dims(&set, RC_MAX_STATE_DIM + 1, 0, 1, mem, sizeof mem),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_init_dims(&set, 0, RC_MAX_PARAM_DIM + 1, 1, mem, sizeof mem),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_init_dims(&set, 1, 1, SIZE_MAX / 2, mem, sizeof mem),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_init(&set, NULL, 1, mem, sizeof mem), RC_E_INVALID_ARG);
  owned_set_t src, dst;
  numbered_set(&src, 4);
  make_set(&dst, 4);
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_particles_resample(NULL, &src.set, 2, &rng, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_resample(&dst.set, NULL, 2, &rng, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 2, NULL, NULL), RC_E_INVALID_ARG);
  const size_t count = src.set.count;
  src.set.count = 0;
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 2, &rng, NULL), RC_E_INVALID_ARG);
  src.set.count = count;
  dst.set.param_dim--;
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 2, &rng, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_copy(&dst.set, &src.set), RC_E_SIZE_MISMATCH);
  dst.set.param_dim++;
  dst.set.state_dim--;
  assert_int_equal(rc_particles_resample(&dst.set, &src.set, 2, &rng, NULL), RC_E_INVALID_ARG);
  dst.set.state_dim++;
  rc_system_t sys;
  rc_system_reference(&sys);
  src.set.param_dim--;
  assert_int_equal(rc_particles_sample_prior(&src.set, 2, &sys, &rng), RC_E_SIZE_MISMATCH);
  src.set.param_dim++;
  /* an empty set's uniform weights touch nothing */
  dst.set.count = 0;
  dst.set.weight[0] = 7.0;
  rc_particles_set_uniform_weights(&dst.set);
  assert_true(dst.set.weight[0] == 7.0);
  double bad = -1.0;
  assert_int_equal(rc_particles_check_values("w", "x", &bad, 1, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_check_values("w", "x", NULL, 1, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_particles_check_values("w", "x", NULL, 0, NULL, 0), RC_OK);
  free(src.mem);
  free(dst.mem);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(dimensions_follow_the_system),
      cmocka_unit_test(init_aligns_every_array_to_64_bytes_inside_the_buffer),
      cmocka_unit_test(init_with_short_buffer_reports_no_memory),
      cmocka_unit_test(init_rejects_null_and_zero_capacity),
      cmocka_unit_test(copy_duplicates_used_entries_of_every_array),
      cmocka_unit_test(copy_into_too_small_or_other_shaped_set_is_refused),
      cmocka_unit_test(prior_sample_matches_every_units_prior),
      cmocka_unit_test(prior_sample_draws_each_unit_independently),
      cmocka_unit_test(prior_sample_draws_particle_by_particle_in_dimension_order),
      cmocka_unit_test(prior_sample_starts_at_initial_state_with_equal_weights),
      cmocka_unit_test(prior_sample_clamps_negative_draws_to_zero),
      cmocka_unit_test(prior_sample_is_reproducible_per_seed),
      cmocka_unit_test(prior_sample_rejects_bad_count_and_null),
      cmocka_unit_test(quantile_interpolates_between_order_statistics),
      cmocka_unit_test(mean_uses_the_weights),
      cmocka_unit_test(resample_of_equal_weights_keeps_every_particle_once),
      cmocka_unit_test(resample_follows_the_weights),
      cmocka_unit_test(resample_carries_every_dimension_of_a_larger_system),
      cmocka_unit_test(resample_rejects_bad_requests),
      cmocka_unit_test(outside_values_must_be_finite_and_not_negative),
      cmocka_unit_test(init_and_resample_refuse_impossible_shapes),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
