/* Particle sets: samples of the degradation states and model parameters
 * (paper Eqs. 5-6), stored as struct-of-arrays with a capacity fixed at init. */
#ifndef RECONF_PARTICLES_H
#define RECONF_PARTICLES_H

#include <stddef.h>

#include "reconf/rng.h"
#include "reconf/status.h"

/* Largest particle set the applications accept (memory is still sized by
 * the caller; this bounds what input may ask for). */
#define RC_MAX_PARTICLES 100000

/* State dimensions, Eq. 18: leak areas (m^2) and eccentricities. */
typedef enum { RC_L1, RC_L2, RC_E1, RC_E2, RC_STATE_DIM } rc_state_dim_t;

/* Parameter dimensions, Eq. 20 for each engine and motor. */
typedef enum {
  RC_CP1,    /* C_P of engine 1, m^2/(Pa s) */
  RC_CN1,    /* C_N of engine 1, m^2/s */
  RC_CP2,
  RC_CN2,
  RC_ALPHA1, /* alpha of motor 1, 1/kW */
  RC_ALPHA2,
  RC_PARAM_DIM
} rc_param_dim_t;

/* Every array holds `capacity` doubles, 64-byte aligned; entries [0, count)
 * are in use. Weights sum to 1 over the used entries. The arrays point into
 * memory owned by the caller (see rc_particles_init). */
typedef struct {
  size_t count;
  size_t capacity;
  double *state[RC_STATE_DIM];
  double *param[RC_PARAM_DIM];
  double *weight;
} rc_particles_t;

/* A normal prior; draws below zero are clamped to zero (reference scenario). */
typedef struct {
  double mean;
  double sd;
} rc_normal_prior_t;

/* Eq. 21, one prior per kind of parameter, shared by both units of a kind. */
typedef struct {
  rc_normal_prior_t c_p;
  rc_normal_prior_t c_n;
  rc_normal_prior_t alpha;
} rc_priors_t;

/* Bytes of memory a set of `capacity` particles needs, alignment included. */
size_t rc_particles_bytes(size_t capacity);

/* Lay out a set of `capacity` particles (count 0) in `mem` (at least
 * rc_particles_bytes(capacity) bytes; the caller keeps ownership).
 * RC_E_INVALID_ARG for NULL or capacity 0, RC_E_NO_MEMORY if mem_size is short. */
rc_status_t rc_particles_init(rc_particles_t *set, size_t capacity, void *mem, size_t mem_size);

/* Copy the used entries of `src` into `dst`. RC_E_CAPACITY if they do not fit. */
rc_status_t rc_particles_copy(rc_particles_t *dst, const rc_particles_t *src);

/* Fill `set` with `count` particles: every particle starts at `initial_state`
 * (RC_STATE_DIM values, Eq. 19) and draws its six parameters independently
 * from `priors` (Eq. 21) with `rng`. Equal weights. */
rc_status_t rc_particles_sample_prior(rc_particles_t *set, size_t count,
                                      const double initial_state[RC_STATE_DIM],
                                      const rc_priors_t *priors, rc_rng_t *rng);

/* Systematic resampling: `count` particles drawn from `src` in proportion to
 * its weights with one uniform draw from `rng`, copied (states and
 * parameters) into `dst` with equal weights. With equal source weights and
 * count == src->count every particle is taken once, in order. When `picked`
 * is not NULL, picked[k] is the source index of dst particle k. Errors:
 * RC_E_INVALID_ARG (NULL, dst == src, empty source, count 0, weights that do
 * not sum to a positive number), RC_E_CAPACITY (count > dst->capacity). */
rc_status_t rc_particles_resample(rc_particles_t *dst, const rc_particles_t *src, size_t count,
                                  rc_rng_t *rng, size_t *picked);

/* Set all weights to 1 / count. */
void rc_particles_set_uniform_weights(rc_particles_t *set);

/* Quantile q in [0, 1] of one state dimension over the used entries, by
 * linear interpolation between order statistics (unweighted). `scratch`
 * holds at least `count` doubles. Returns NAN for an empty set. */
double rc_particles_state_quantile(const rc_particles_t *set, rc_state_dim_t dim, double q,
                                   double *scratch);

/* Weighted mean of one state dimension. */
double rc_particles_state_mean(const rc_particles_t *set, rc_state_dim_t dim);

#endif
