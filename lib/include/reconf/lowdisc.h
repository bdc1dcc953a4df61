/* Prior particle sets other than independent random draws: a scrambled
 * Sobol low-discrepancy set mapped through the priors' inverse CDFs
 * (docs/propagation.md). The planner sees only the particles; this module
 * decides where in the prior they sit. */
#ifndef RECONF_LOWDISC_H
#define RECONF_LOWDISC_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/particles.h"
#include "reconf/rng.h"
#include "reconf/status.h"
#include "reconf/system.h"

/* How a prior particle set is made. */
typedef enum {
  RC_PARTICLE_SET_RANDOM, /* independent draws (rc_particles_sample_prior) */
  RC_PARTICLE_SET_SOBOL,  /* Owen-scrambled Sobol points on the priors (rc_lowdisc_sample_prior) */
  RC_PARTICLE_SETS        /* count, not a kind */
} rc_particle_set_t;

/* The kind a prior estimate is made with unless the caller says otherwise
 * (rc_sim_create, reconf-sim, Python): Sobol sets estimate risk 1.6 to 6.6
 * times closer to the truth at the same size (docs/propagation.md, "The
 * default"). */
#define RC_DEFAULT_PARTICLE_SET RC_PARTICLE_SET_SOBOL

/* "random", "sobol"; NULL out of range. */
const char *rc_particle_set_name(rc_particle_set_t kind);
/* RC_E_NOT_FOUND for an unknown name (*out unchanged). */
rc_status_t rc_particle_set_parse(const char *name, rc_particle_set_t *out);

/* Sobol dimensions available: one per parameter a system can have. */
#define RC_SOBOL_MAX_DIM RC_MAX_PARAM_DIM
/* Binary digits of each coordinate. */
#define RC_SOBOL_BITS 32

/* The first `dim` dimensions of the Sobol sequence with Joe and Kuo's
 * direction numbers (docs/propagation.md), optionally Owen-scrambled. The
 * struct is plain data (about 4 KiB): it lives on the caller's stack. */
typedef struct {
  size_t dim;
  uint32_t v[RC_SOBOL_MAX_DIM][RC_SOBOL_BITS]; /* direction numbers, v[d][k] = m_{k+1} 2^(31-k) */
  uint64_t seed[RC_SOBOL_MAX_DIM];             /* per-dimension scrambling key */
  int scrambled;
} rc_sobol_t;

/* Set up `dim` (1..RC_SOBOL_MAX_DIM) dimensions. With `rng` NULL the points
 * are the unscrambled sequence; otherwise one 64-bit key per dimension is
 * drawn from `rng` (dimension order) for nested uniform (Owen) scrambling,
 * so one seed gives one point set. RC_E_INVALID_ARG for NULL or dim out of
 * range. */
rc_status_t rc_sobol_init(rc_sobol_t *sobol, size_t dim, rc_rng_t *rng);

/* The RC_SOBOL_BITS binary digits of coordinate `d` (< dim) of point
 * `index` (0-based, Gray-code order as in Joe and Kuo's generator), after
 * scrambling when the sequence is scrambled. */
uint32_t rc_sobol_digits(const rc_sobol_t *sobol, uint32_t index, size_t d);

/* The same coordinate as a number in [0, 1): digits * 2^-32. */
double rc_sobol_coordinate(const rc_sobol_t *sobol, uint32_t index, size_t d);

/* The standard normal quantile Phi^-1(p) for p in (0, 1); -INFINITY at 0,
 * INFINITY at 1, NAN outside [0, 1]. Relative error below 1e-13. */
double rc_normal_quantile(double p);

/* Fill `set` with `count` particles of `kind`, every particle at the units'
 * initial states (Eq. 19) with equal weights. RANDOM is
 * rc_particles_sample_prior. SOBOL: parameter dimension d of particle i is
 * max(0, mean + sd * Phi^-1(u)) (the clamped normal prior of Eq. 21) with
 * u = (digits + 1/2) 2^-32 from coordinate d of point i of a Sobol
 * sequence scrambled with keys drawn from `rng`; a set is the prefix of any
 * larger set drawn from the same seed. Errors as rc_particles_sample_prior
 * (SOBOL: RC_E_CAPACITY also above 2^32 - 1 particles), and
 * RC_E_INVALID_ARG for an unknown kind. */
rc_status_t rc_lowdisc_sample_prior(rc_particles_t *set, size_t count, const rc_system_t *sys,
                                    rc_particle_set_t kind, rc_rng_t *rng);

#endif
