/* Vessel model: steady-state propulsion power for a required speed
 * (paper Eqs. 10-15, Table 1). */
#ifndef RECONF_VESSEL_H
#define RECONF_VESSEL_H

#include "reconf/status.h"

typedef struct {
  double mass_kg;                /* M; unused in steady state, kept for Eq. 10 */
  double thrust_deduction;       /* t_d, in [0, 1) */
  double water_resistance_coeff; /* C_F + C_R */
  double air_resistance_coeff;   /* C_air */
  double frontal_area_m2;        /* A_T, above water */
  double wetted_area_m2;         /* S */
  double water_density_kg_m3;    /* rho_w */
  double air_density_kg_m3;      /* rho_air */
  double loss_factor;            /* beta, 1 when the propeller stays in water */
  double propeller_diameter_m;   /* D */
  double wake_fraction;          /* w, in [0, 1) */
  double propellers;             /* propellers sharing thrust equally (2) */
  double kt_intercept;           /* K_T = kt_intercept - kt_slope * J */
  double kt_slope;
  double kp_intercept;           /* K_P = kp_intercept - kp_slope * J */
  double kp_slope;
} rc_vessel_params_t;

/* Table 1 values and the page's propeller coefficients. */
void rc_vessel_params_default(rc_vessel_params_t *params);

/* Solution of the steady state at one speed. */
typedef struct {
  double propeller_rps; /* n, positive root of the thrust balance */
  double advance_ratio; /* J = U (1 - w) / (n D) */
  double power_kw;      /* total propulsion power, Eq. 15 */
} rc_vessel_operating_point_t;

/* Solve T (1 - t_d) = R_ship for propeller speed at `speed_mps` >= 0 and
 * return the operating point. Speed 0 gives n = 0, J = 0 and 0 kW.
 * Returns RC_E_INVALID_ARG for NULL pointers, a negative or non-finite
 * speed, or parameters that give no positive root. */
rc_status_t rc_vessel_operating_point(const rc_vessel_params_t *params, double speed_mps,
                                      rc_vessel_operating_point_t *out);

#endif
