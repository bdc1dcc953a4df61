/* Low-discrepancy prior particle sets (reconf/lowdisc.h, docs/propagation.md).
 *
 * 1. The Sobol sequence: per dimension, direction numbers from a primitive
 *    polynomial and initial values m_1..m_s (Joe and Kuo 2008, the file
 *    new-joe-kuo-6.21201), extended by the Bratley-Fox recurrence; point n is
 *    the XOR of the direction numbers picked by the bits of n's Gray code.
 * 2. Owen (nested uniform) scrambling: digit k of a coordinate is flipped by
 *    a hash of the dimension's key and the k digits above it, so points that
 *    share a leading interval are permuted alike and every elementary
 *    interval keeps its count of points, while each point is uniform on
 *    [0, 1).
 * 3. The scrambled digits, centred in their 2^-32 cell, go through each
 *    parameter's clamped normal prior (Eq. 21) by the normal quantile.
 *
 * Everything is computed in the caller's structs; nothing is allocated. */
#include "reconf/lowdisc.h"

#include <assert.h>
#include <math.h>
#include <string.h>

static const char *const set_names[RC_PARTICLE_SETS] = {"random", "sobol"};

const char *rc_particle_set_name(rc_particle_set_t kind) {
  return (unsigned)kind < RC_PARTICLE_SETS ? set_names[kind] : NULL;
}

rc_status_t rc_particle_set_parse(const char *name, rc_particle_set_t *out) {
  for (int i = 0; name != NULL && out != NULL && i < RC_PARTICLE_SETS; i++) {
    if (strcmp(set_names[i], name) == 0) {
      *out = (rc_particle_set_t)i;
      return RC_OK;
    }
  }
  return RC_E_NOT_FOUND;
}

/* Joe and Kuo's rows for dimensions 2..32: the degree s of the primitive
 * polynomial, its inner coefficients a (binary, a_1 first) and m_1..m_s.
 * Dimension 1 (the van der Corput sequence, every m_k = 1) needs no row. */
typedef struct {
  unsigned char s;
  unsigned char a;
  unsigned short m[7];
} direction_row_t;

static const direction_row_t joe_kuo[RC_SOBOL_MAX_DIM - 1] = {
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},
    {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}},
    {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},
    {6, 19, {1, 1, 1, 15, 7, 5}},
    {6, 22, {1, 3, 1, 15, 13, 25}},
    {6, 25, {1, 1, 5, 5, 19, 61}},
    {7, 1, {1, 3, 7, 11, 23, 15, 103}},
    {7, 4, {1, 3, 7, 13, 13, 15, 69}},
    {7, 7, {1, 1, 3, 13, 7, 35, 63}},
    {7, 8, {1, 3, 5, 9, 1, 25, 53}},
    {7, 14, {1, 3, 1, 13, 9, 35, 107}},
    {7, 19, {1, 3, 1, 5, 27, 61, 31}},
    {7, 21, {1, 1, 5, 11, 19, 41, 61}},
    {7, 28, {1, 3, 5, 3, 3, 13, 69}},
    {7, 31, {1, 1, 7, 13, 1, 19, 1}},
    {7, 32, {1, 3, 7, 5, 13, 19, 59}},
    {7, 37, {1, 1, 3, 9, 25, 29, 41}},
    {7, 41, {1, 3, 5, 13, 23, 1, 55}},
    {7, 42, {1, 3, 7, 3, 13, 59, 17}},
};

/* Direction numbers of one dimension, left-aligned: v[k] = m_{k+1} 2^(31-k). */
static void directions(size_t d, uint32_t *v) {
  if (d == 0) {
    for (int k = 0; k < RC_SOBOL_BITS; k++) {
      v[k] = (uint32_t)1 << (31 - k);
    }
    return;
  }
  const direction_row_t *row = &joe_kuo[d - 1];
  const int s = row->s;
  assert(s >= 1 && s <= 7);
  for (int k = 0; k < s; k++) {
    v[k] = (uint32_t)row->m[k] << (31 - k);
  }
  /* Bratley-Fox: m_k = m_{k-s} ^ (m_{k-s} << s) ^ sum_j a_j (m_{k-j} << j),
   * which left-aligned reads v[k] = v[k-s] ^ (v[k-s] >> s) ^ sum_j a_j v[k-j]. */
  for (int k = s; k < RC_SOBOL_BITS; k++) {
    uint32_t x = v[k - s] ^ (v[k - s] >> s);
    for (int j = 1; j < s; j++) {
      if ((row->a >> (s - 1 - j)) & 1u) {
        x ^= v[k - j];
      }
    }
    v[k] = x;
  }
}

rc_status_t rc_sobol_init(rc_sobol_t *sobol, size_t dim, rc_rng_t *rng) {
  if (sobol == NULL || dim == 0 || dim > RC_SOBOL_MAX_DIM) {
    return RC_E_INVALID_ARG;
  }
  memset(sobol, 0, sizeof *sobol);
  sobol->dim = dim;
  sobol->scrambled = rng != NULL;
  for (size_t d = 0; d < dim; d++) {
    directions(d, sobol->v[d]);
    sobol->seed[d] = rng != NULL ? rc_rng_next(rng) : 0;
  }
  return RC_OK;
}

/* MurmurHash3's 64-bit finaliser: every input bit reaches every output bit. */
static uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 33)) * 0xff51afd7ed558ccdULL;
  z = (z ^ (z >> 33)) * 0xc4ceb9fe1a85ec53ULL;
  return z ^ (z >> 33);
}

/* Nested uniform scrambling of 32 digits: the node of digit k in the binary
 * tree is 1 followed by the k digits above it; the key's hash of the node
 * decides whether that digit flips. */
static uint32_t owen_scramble(uint32_t x, uint64_t key) {
  uint32_t out = x;
  for (int k = 0; k < RC_SOBOL_BITS; k++) {
    const uint64_t above = k == 0 ? 0 : x >> (RC_SOBOL_BITS - k);
    const uint64_t node = ((uint64_t)1 << k) | above;
    out ^= (uint32_t)(mix64(key ^ mix64(node)) & 1u) << (31 - k);
  }
  return out;
}

uint32_t rc_sobol_digits(const rc_sobol_t *sobol, uint32_t index, size_t d) {
  assert(sobol != NULL && d < sobol->dim);
  uint32_t gray = index ^ (index >> 1);
  uint32_t x = 0;
  for (int k = 0; gray != 0; k++, gray >>= 1) {
    if (gray & 1u) {
      x ^= sobol->v[d][k];
    }
  }
  return sobol->scrambled ? owen_scramble(x, sobol->seed[d]) : x;
}

double rc_sobol_coordinate(const rc_sobol_t *sobol, uint32_t index, size_t d) {
  return (double)rc_sobol_digits(sobol, index, d) * 0x1.0p-32;
}

/* Standard normal CDF. */
static double normal_cdf(double x) { return 0.5 * erfc(-x / sqrt(2.0)); }

/* Acklam's rational approximation of the normal quantile (relative error
 * 1.15e-9) for p in (0, 1). */
static double quantile_guess(double p) {
  static const double a[6] = {-3.969683028665376e+01, 2.209460984245205e+02,
                              -2.759285104469687e+02, 1.383577518672690e+02,
                              -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[5] = {-5.447609879822406e+01, 1.615858368580409e+02,
                              -1.556989798598866e+02, 6.680131188771972e+01,
                              -1.328068155288572e+01};
  static const double c[6] = {-7.784894002430293e-03, -3.223964580411365e-01,
                              -2.400758277161838e+00, -2.549732539343734e+00,
                              4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[4] = {7.784695709041462e-03, 3.224671290700398e-01,
                              2.445134137142996e+00, 3.754408661907416e+00};
  const double low = 0.02425;
  if (p >= low && p <= 1.0 - low) {
    const double q = p - 0.5, r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
           (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  const double q = sqrt(-2.0 * log(p < low ? p : 1.0 - p));
  const double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
                   ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  return p < low ? x : -x;
}

double rc_normal_quantile(double p) {
  if (!(p >= 0.0 && p <= 1.0)) {
    return NAN;
  }
  if (p == 0.0 || p == 1.0) {
    return p == 0.0 ? -INFINITY : INFINITY;
  }
  /* One Halley step on Phi(x) = p takes the guess to full precision. */
  double x = quantile_guess(p);
  const double e = normal_cdf(x) - p;
  const double u = e * sqrt(2.0 * 3.14159265358979323846) * exp(0.5 * x * x);
  x -= u / (1.0 + 0.5 * x * u);
  assert(isfinite(x));
  return x;
}

/* Parameter dimension d of particles [0, count) from coordinate d. */
static void fill_dimension(rc_particles_t *set, size_t count, const rc_sobol_t *sobol, size_t d,
                           const rc_normal_prior_t *prior) {
  assert(d < sobol->dim && count <= set->capacity);
  for (size_t i = 0; i < count; i++) {
    const double u = ((double)rc_sobol_digits(sobol, (uint32_t)i, d) + 0.5) * 0x1.0p-32;
    const double x = prior->mean + prior->sd * rc_normal_quantile(u);
    set->param[d][i] = x > 0.0 ? x : 0.0; /* Eq. 21's clamp */
  }
}

rc_status_t rc_lowdisc_sample_prior(rc_particles_t *set, size_t count, const rc_system_t *sys,
                                    rc_particle_set_t kind, rc_rng_t *rng) {
  if (kind == RC_PARTICLE_SET_RANDOM) {
    return rc_particles_sample_prior(set, count, sys, rng);
  }
  if (set == NULL || sys == NULL || rng == NULL || count == 0 || kind != RC_PARTICLE_SET_SOBOL) {
    return RC_E_INVALID_ARG;
  }
  if (set->state_dim != sys->state_dim || set->param_dim != sys->param_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  if (count > set->capacity || count > (size_t)UINT32_MAX) { /* Sobol indices are 32-bit */
    return RC_E_CAPACITY;
  }
  rc_sobol_t sobol;
  if (sys->param_dim > 0 && rc_sobol_init(&sobol, sys->param_dim, rng) != RC_OK) {
    return RC_E_INVALID_ARG;
  }
  set->count = count;
  for (size_t u = 0; u < sys->units; u++) {
    const rc_unit_t *unit = &sys->unit[u];
    const rc_kind_t *kind = rc_system_unit_kind(sys, u);
    for (size_t d = 0; d < kind->states; d++) {
      const double x0 = rc_system_initial_state(sys, u, d);
      for (size_t i = 0; i < count; i++) {
        set->state[unit->state_dim + d][i] = x0;
      }
    }
    for (size_t k = 0; k < kind->params; k++) {
      const rc_normal_prior_t prior = rc_system_prior(sys, u, k);
      fill_dimension(set, count, &sobol, unit->param_dim + k, &prior);
    }
  }
  rc_particles_set_uniform_weights(set);
  return RC_OK;
}
