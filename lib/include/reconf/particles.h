/* Particle sets: samples of the degradation states and model parameters
 * (paper Eqs. 5-6), stored as struct-of-arrays with a capacity fixed at init. */
#ifndef RECONF_PARTICLES_H
#define RECONF_PARTICLES_H

#include <stddef.h>

#include "reconf/rng.h"
#include "reconf/status.h"
#include "reconf/system.h"

/* Largest particle set the applications accept (memory is still sized by
 * the caller; this bounds what input may ask for). */
#define RC_MAX_PARTICLES 100000

/* A set's dimensions come from the system (system.h: one state per unit,
 * one or two parameters per unit, in unit order). Every array holds
 * `capacity` doubles, 64-byte aligned; entries [0, count) are in use.
 * Weights sum to 1 over the used entries. The arrays point into memory
 * owned by the caller (see rc_particles_init). */
typedef struct {
  size_t count;
  size_t capacity;
  size_t state_dim;
  size_t param_dim;
  double *state[RC_MAX_STATE_DIM];
  double *param[RC_MAX_PARAM_DIM];
  double *weight;
} rc_particles_t;

/* Bytes of memory a set of `capacity` particles of `sys`'s dimensions
 * needs, alignment included. */
size_t rc_particles_bytes(const rc_system_t *sys, size_t capacity);

/* Lay out a set of `capacity` particles (count 0) of `sys`'s dimensions in
 * `mem` (at least rc_particles_bytes(sys, capacity) bytes; the caller keeps
 * ownership). RC_E_INVALID_ARG for NULL or capacity 0, RC_E_NO_MEMORY if
 * mem_size is short. */
rc_status_t rc_particles_init(rc_particles_t *set, const rc_system_t *sys, size_t capacity,
                              void *mem, size_t mem_size);

/* The same for explicit dimensions (state_dim <= RC_MAX_STATE_DIM,
 * param_dim <= RC_MAX_PARAM_DIM), for callers that see no system. */
size_t rc_particles_bytes_dims(size_t state_dim, size_t param_dim, size_t capacity);
rc_status_t rc_particles_init_dims(rc_particles_t *set, size_t state_dim, size_t param_dim,
                                   size_t capacity, void *mem, size_t mem_size);

/* Copy the used entries of `src` into `dst`. RC_E_CAPACITY if they do not
 * fit, RC_E_SIZE_MISMATCH if the dimensions differ. */
rc_status_t rc_particles_copy(rc_particles_t *dst, const rc_particles_t *src);

/* Fill `set` with `count` particles: every particle starts at the units'
 * initial states (Eq. 19) and draws its parameters independently from the
 * units' priors (Eq. 21) with `rng`, particle by particle in dimension
 * order. Equal weights. */
rc_status_t rc_particles_sample_prior(rc_particles_t *set, size_t count, const rc_system_t *sys,
                                      rc_rng_t *rng);

/* Systematic resampling: `count` particles drawn from `src` in proportion to
 * its weights with one uniform draw from `rng`, copied (states and
 * parameters) into `dst` with equal weights. With equal source weights and
 * count == src->count every particle is taken once, in order. When `picked`
 * is not NULL, picked[k] is the source index of dst particle k. Errors:
 * RC_E_INVALID_ARG (NULL, dst == src, empty source, count 0, weights that do
 * not sum to a positive number), RC_E_CAPACITY (count > dst->capacity). */
rc_status_t rc_particles_resample(rc_particles_t *dst, const rc_particles_t *src, size_t count,
                                  rc_rng_t *rng, size_t *picked);

/* Values from outside (a message, a caller's arrays): the `n` entries of
 * `v` must be present, finite and >= 0. On failure RC_E_INVALID_ARG with a
 * line in why[why_size] naming `name`, the entry and `label`:
 * "states[2][7] (M1 eccentricity) = -1: must be >= 0". */
rc_status_t rc_particles_check_values(const char *name, const char *label, const double *v,
                                      size_t n, char *why, size_t why_size);

/* rc_particles_check_values over rows [0, count) of states (is_state
 * non-zero; named "states[d]") or parameters ("params[d]"), each labelled
 * with its unit (rc_system_dim_label). */
rc_status_t rc_particles_check_rows(const rc_system_t *sys, int is_state, double *const *rows,
                                    size_t count, size_t n, char *why, size_t why_size);

/* Set all weights to 1 / count. */
void rc_particles_set_uniform_weights(rc_particles_t *set);

/* Quantile q in [0, 1] of one state dimension over the used entries, by
 * linear interpolation between order statistics (unweighted). `scratch`
 * holds at least `count` doubles. Returns NAN for an empty set. */
double rc_particles_state_quantile(const rc_particles_t *set, size_t dim, double q,
                                   double *scratch);

/* Weighted mean of one state dimension. */
double rc_particles_state_mean(const rc_particles_t *set, size_t dim);

/* Weighted mean of one parameter dimension. */
double rc_particles_param_mean(const rc_particles_t *set, size_t dim);

#endif
