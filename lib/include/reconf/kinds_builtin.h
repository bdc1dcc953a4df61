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

/* A centrifugal pump with impeller and bearing wear (ProgPy's
 * CentrifugalPumpWithWear, reduced: docs/kind_centrifugal_pump.md): eight
 * states (impeller coefficient A, the bearings' friction coefficients, their
 * and the oil's steady temperatures, the speed and the flow of the last
 * step), three parameters (the wear rates wA, wRadial, wThrust). */
typedef struct {
  double step_hours;               /* a mission step's duration (group-wide) */
  double ambient_k;                /* Tamb (group-wide) */
  double suction_pa, discharge_pa; /* psuc, pdisch (group-wide) */
  double max_speed_rad_s;          /* the fastest the drive may turn it */
  double head_b;                   /* b in ppump = A w^2 + b w Q */
  double flow_c;                   /* c in Q = c sqrt(deltaP) */
  double leak_c;                   /* cLeak ALeak */
  double area, area_limit;         /* A at step 0, and its limit */
  double r_radial, r_thrust;       /* rRadial, rThrust at step 0 */
  double h_thrust_amb, h_thrust_oil, h_radial_amb, h_radial_oil; /* HThrust1,2, HRadial1,2 */
  double h_oil_thrust, h_oil_radial, h_oil_amb;                  /* HOil1, HOil2, HOil3 */
  double thrust_limit_k, radial_limit_k, oil_limit_k;            /* the overheat limits */
  double thrust_k, radial_k, oil_k; /* temperatures at step 0 */
  double speed0, flow0;             /* speed and flow at step 0: at rest, 0 (not keys) */
  double w_a_mean, w_a_sd, w_radial_mean, w_radial_sd, w_thrust_mean, w_thrust_sd;
  double temperature_reading_sd_k, speed_reading_sd_rad_s;
} rc_centrifugal_pump_t;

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

static inline rc_centrifugal_pump_t rc_centrifugal_pump_get(const rc_kind_block_t *block) {
  rc_centrifugal_pump_t u;
  memcpy(&u, block->bytes, sizeof u);
  return u;
}
static inline void rc_centrifugal_pump_set(rc_kind_block_t *block,
                                           const rc_centrifugal_pump_t *u) {
  memcpy(block->bytes, u, sizeof *u);
}

#endif
