#include "reconf/rng.h"

#include <assert.h>
#include <math.h>
#include <stddef.h>

/* splitmix64 spreads any seed over the 256-bit state, as xoshiro's authors
 * recommend, so that nearby seeds give unrelated streams. */
static uint64_t splitmix64(uint64_t *x) {
  uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

void rc_rng_seed(rc_rng_t *rng, uint64_t seed) {
  assert(rng != NULL);
  uint64_t x = seed;
  for (int i = 0; i < 4; i++) {
    rng->s[i] = splitmix64(&x);
  }
  rng->has_spare = 0;
  rng->spare_normal = 0.0;
}

uint64_t rc_rng_next(rc_rng_t *rng) {
  assert(rng != NULL);
  uint64_t *s = rng->s;
  const uint64_t result = rotl(s[1] * 5, 7) * 9;
  const uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}

double rc_rng_uniform(rc_rng_t *rng) {
  return (double)(rc_rng_next(rng) >> 11) * 0x1.0p-53;
}

uint32_t rc_rng_below(rc_rng_t *rng, uint32_t n) {
  assert(n > 0);
  /* Rejection keeps every value equally likely; the loop ends with
   * probability > 1/2 per pass, bounded here for the Power-of-Ten rule. */
  const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  for (int pass = 0; pass < 64; pass++) {
    uint64_t x = rc_rng_next(rng);
    if (x < limit) {
      return (uint32_t)(x % n);
    }
  }
  return (uint32_t)(rc_rng_next(rng) % n);
}

double rc_rng_normal(rc_rng_t *rng, double mean, double sd) {
  assert(rng != NULL);
  if (rng->has_spare) {
    rng->has_spare = 0;
    return mean + sd * rng->spare_normal;
  }
  /* Marsaglia's polar method: two deviates per accepted pair. */
  for (int pass = 0; pass < 1000; pass++) {
    double u = 2.0 * rc_rng_uniform(rng) - 1.0;
    double v = 2.0 * rc_rng_uniform(rng) - 1.0;
    double r2 = u * u + v * v;
    if (r2 > 0.0 && r2 < 1.0) {
      double f = sqrt(-2.0 * log(r2) / r2);
      rng->spare_normal = v * f;
      rng->has_spare = 1;
      return mean + sd * u * f;
    }
  }
  return mean; /* unreachable in practice: acceptance is pi/4 per pass */
}

void rc_rng_split(rc_rng_t *rng, rc_rng_t *child) {
  assert(rng != NULL && child != NULL);
  rc_rng_seed(child, rc_rng_next(rng));
}
