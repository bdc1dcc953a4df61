/* Seeded pseudo-random generator. Every random draw in reconf comes from an
 * rc_rng_t that the caller owns and passes in, so one seed gives one result. */
#ifndef RECONF_RNG_H
#define RECONF_RNG_H

#include <stdint.h>

/* xoshiro256** state plus a cached second normal deviate (polar method). */
typedef struct {
  uint64_t s[4];
  double spare_normal;
  int has_spare;
} rc_rng_t;

/* Seed the generator; every seed (0 included) gives a distinct valid state. */
void rc_rng_seed(rc_rng_t *rng, uint64_t seed);

/* Next raw 64-bit output. */
uint64_t rc_rng_next(rc_rng_t *rng);

/* Uniform double in [0, 1) with 53 random bits. */
double rc_rng_uniform(rc_rng_t *rng);

/* Uniform integer in [0, n), n > 0, without modulo bias. */
uint32_t rc_rng_below(rc_rng_t *rng, uint32_t n);

/* Normal deviate with the given mean and standard deviation. */
double rc_rng_normal(rc_rng_t *rng, double mean, double sd);

/* Derive an independent generator from this one (for a sub-stream such as
 * the true vehicle vs. the monitor) without disturbing reproducibility. */
void rc_rng_split(rc_rng_t *rng, rc_rng_t *child);

#endif
