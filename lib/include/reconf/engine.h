/* Diesel engine surrogate with the boost-leak failure mode (paper Eq. 16,
 * Tables 2-4, and the reference scenario's surrogate of the Simulink model),
 * and the CVODE integrator of the leak growth ODE. */
#ifndef RECONF_ENGINE_H
#define RECONF_ENGINE_H

#include <stddef.h>

#include "reconf/status.h"

#define RC_MAX_VIBRATION_POINTS 16
/* Engines (blocks of entries with their own parameters) one integrator holds. */
#define RC_ENGINE_MAX_BLOCKS 8

/* The integrator of the leak ODE (rc_engine_integrate; docs/performance.md,
 * "Integrators for the leak ODE"). */
typedef enum {
  RC_LEAK_INTEGRATOR_CVODE = 0, /* one CVODE (Adams) system over every entry */
  RC_LEAK_INTEGRATOR_DP54 = 1,  /* Dormand-Prince 5(4), each entry its own steps */
} rc_leak_integrator_t;
#define RC_LEAK_INTEGRATORS 2

typedef struct {
  double rated_power_kw;        /* P_rated */
  double min_power_fraction;    /* f: share of P_rated left with no boost at all */
  double critical_leak_area_m2; /* A_c in g(A) = 1 / (1 + A / A_c) */
  double max_leak_area_m2;      /* A_L,max: the leak stops growing there */
  double boost_pressure_pa;     /* dp_rated: boost at full load, no leak */
  double ambient_pressure_pa;   /* p_amb */
  double idle_speed_rpm;        /* N at zero load */
  double speed_range_rpm;       /* N rises by this much from zero to full load */
  size_t vibration_points;      /* rows of Table 3 in use */
  double vibration_speed_rpm[RC_MAX_VIBRATION_POINTS]; /* strictly increasing */
  double vibration_factor[RC_MAX_VIBRATION_POINTS];    /* f_N at each speed */
  double operating_hours;       /* hours of operation integrated per step */
  double rel_tol;               /* CVODE relative tolerance */
  double abs_tol_m2;            /* CVODE absolute tolerance on leak area */
  rc_leak_integrator_t integrator; /* of the leak ODE; params[0]'s for a whole integrator */
} rc_engine_params_t;

/* The reference scenario's values. */
void rc_engine_params_default(rc_engine_params_t *params);

/* --- Surrogate engine, one engine with leak area `leak_m2` --- */

/* Boost retention g(A) in (0, 1]. */
double rc_engine_boost_retention(const rc_engine_params_t *p, double leak_m2);

/* Available power P_max(A) in kW, and the same from the three numbers it
 * needs (P_rated, f, A_c). */
double rc_engine_max_power_kw(const rc_engine_params_t *p, double leak_m2);
double rc_engine_max_power_of(double rated_kw, double min_fraction, double critical_m2,
                              double leak_m2);

/* Load fraction u = min(P_e / P_max(A), 1) for a power share P_e >= 0. */
double rc_engine_load_fraction(const rc_engine_params_t *p, double leak_m2, double share_kw);

/* Vibration factor f_N(N) by linear interpolation of Table 3; clamped to the
 * first and last rows outside the table. */
double rc_engine_vibration_factor(const rc_engine_params_t *p, double speed_rpm);

/* Right-hand side of the leak ODE, dA/dt in m^2/s, for a running engine with
 * power share `share_kw` and parameters C_P (m^2/(Pa s)) and C_N (m^2/s).
 * Zero once A >= A_L,max. */
double rc_engine_leak_rate(const rc_engine_params_t *p, double leak_m2, double share_kw,
                           double c_p, double c_n);

/* --- Integrator: CVODE over a vector of leak areas --- */

/* Opaque: SUNDIALS context, CVODE memory, state vector, parameter arrays,
 * all allocated once at create for a fixed vector length. */
typedef struct rc_engine_integrator rc_engine_integrator_t;

/* Create an integrator for vectors of exactly blocks * block_length leak
 * areas: `blocks` (1..RC_ENGINE_MAX_BLOCKS) engines, entry k using the
 * parameters params[k / block_length] (copied); the CVODE tolerances are
 * params[0]'s. Allocates everything it will ever need; NULL on bad
 * arguments, allocation or CVODE set-up failure. */
rc_engine_integrator_t *rc_engine_integrator_create(const rc_engine_params_t *params,
                                                    size_t blocks, size_t block_length);

/* Free everything; NULL is accepted. */
void rc_engine_integrator_destroy(rc_engine_integrator_t *integ);

/* Vector length fixed at create. */
size_t rc_engine_integrator_length(const rc_engine_integrator_t *integ);

/* Integrate every entry k of `leak_m2` (in place) over `duration_s` seconds of
 * operation as one CVODE system. Entry k uses c_p[k], c_n[k] and share_kw[k];
 * an entry with running[k] == 0 is an engine that is off and stays unchanged.
 * Results are clamped to [0, A_L,max]: the entries below A_L,max are
 * integrated without the hold and then clamped, which is the held solution
 * (the solution of a scalar autonomous ODE is monotone) without the jump in
 * the right-hand side. Arrays have the integrator's length.
 * The integrator is params[0].integrator's: CVODE, or the Dormand-Prince
 * 5(4) pair with each entry's own steps and error test (docs/performance.md).
 * Returns RC_E_SOLVER (with the CVODE flag in *cvode_flag if not NULL; -1
 * for the pair, 0 when it succeeds) when the integrator fails; the input is
 * then left unchanged. */
rc_status_t rc_engine_integrate(rc_engine_integrator_t *integ, double *leak_m2,
                                const double *c_p, const double *c_n, const double *share_kw,
                                const unsigned char *running, double duration_s,
                                int *cvode_flag);

/* The same integration with the classical fixed-step Runge-Kutta method
 * (RK4, `substeps` equal steps of duration_s / substeps, substeps >= 1):
 * a cheaper integrator for rollouts, accurate where the ODE is smooth (see
 * docs/performance.md for its measured error). blocks * block_length
 * entries laid out as for rc_engine_integrate, no solver state. */
rc_status_t rc_engine_integrate_rk4(const rc_engine_params_t *params, size_t blocks,
                                    double *leak_m2, const double *c_p, const double *c_n,
                                    const double *share_kw, const unsigned char *running,
                                    size_t block_length, double duration_s, unsigned substeps);

/* Number of internal CVODE steps taken by the last successful integration
 * (for the Runge-Kutta pair: its rounds, the steps of the slowest entry). */
long rc_engine_integrator_last_steps(const rc_engine_integrator_t *integ);

#endif
