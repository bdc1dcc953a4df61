/* The built-in kinds' blocks (kind.h): what a boost_leak or an eccentricity
 * unit is made of, for programs and tests that read or set a field by name.
 * Everything else reaches them through their tables. */
#ifndef RECONF_KINDS_BUILTIN_H
#define RECONF_KINDS_BUILTIN_H

#include <string.h>

#include "reconf/engine.h"
#include "reconf/kind.h"
#include "reconf/motor.h"

/* A diesel generator with a boost leak (Eq. 16): one state (its leak area),
 * two parameters (C_P, C_N). */
typedef struct {
  rc_engine_params_t engine;
  double c_p_mean, c_p_sd; /* prior of C_P, m^2/(Pa s) (Eq. 21) */
  double c_n_mean, c_n_sd; /* prior of C_N, m^2/s */
  double leak_area_m2;     /* at step 0 (Eq. 19) */
  double reading_sd_m2;    /* a leak-area reading's noise (docs/monitor.md) */
} rc_boost_leak_t;

/* A motor with eccentricity growth (Eq. 17): one state (its eccentricity),
 * one parameter (alpha). */
typedef struct {
  rc_motor_params_t motor;
  double alpha_mean, alpha_sd; /* prior of alpha, 1/kW */
  double eccentricity;         /* at step 0 */
  double reading_log_sd;       /* sd of an eccentricity reading's log */
} rc_eccentricity_t;

/* A unit's block copied out as its kind's struct, and back in (the caller
 * knows the kind; kind.h says why a block is copied, not cast). */
static inline rc_boost_leak_t rc_boost_leak_get(const rc_kind_block_t *block) {
  rc_boost_leak_t u;
  memcpy(&u, block->bytes, sizeof u);
  return u;
}
static inline void rc_boost_leak_set(rc_kind_block_t *block, const rc_boost_leak_t *u) {
  memcpy(block->bytes, u, sizeof *u);
}
static inline rc_eccentricity_t rc_eccentricity_get(const rc_kind_block_t *block) {
  rc_eccentricity_t u;
  memcpy(&u, block->bytes, sizeof u);
  return u;
}
static inline void rc_eccentricity_set(rc_kind_block_t *block, const rc_eccentricity_t *u) {
  memcpy(block->bytes, u, sizeof *u);
}

#endif
