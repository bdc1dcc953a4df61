#include "reconf/vessel.h"

#include <assert.h>
#include <math.h>
#include <stddef.h>

#define RC_PI 3.14159265358979323846

void rc_vessel_params_default(rc_vessel_params_t *params) {
  assert(params != NULL);
  *params = (rc_vessel_params_t){
      .mass_kg = 145000.0,
      .thrust_deduction = 0.2,
      .water_resistance_coeff = 0.0043,
      .air_resistance_coeff = 0.8,
      .frontal_area_m2 = 9.0,
      .wetted_area_m2 = 100.0,
      .water_density_kg_m3 = 1023.0,
      .air_density_kg_m3 = 1.225,
      .loss_factor = 1.0,
      .propeller_diameter_m = 1.4,
      .wake_fraction = 0.1,
      .propellers = 2.0,
      .kt_intercept = 0.4,
      .kt_slope = 0.364,
      .kp_intercept = 0.06,
      .kp_slope = 0.0545,
  };
}

/* Eqs. 11-12: R_ship = 0.5 (C_F + C_R) rho_w U^2 S + 0.5 C_air rho_air U^2 A_T. */
static double resistance_n(const rc_vessel_params_t *p, double u) {
  double water = 0.5 * p->water_resistance_coeff * p->water_density_kg_m3 * p->wetted_area_m2;
  double air = 0.5 * p->air_resistance_coeff * p->air_density_kg_m3 * p->frontal_area_m2;
  return (water + air) * u * u;
}

rc_status_t rc_vessel_operating_point(const rc_vessel_params_t *p, double speed_mps,
                                      rc_vessel_operating_point_t *out) {
  if (p == NULL || out == NULL || !isfinite(speed_mps) || speed_mps < 0.0) {
    return RC_E_INVALID_ARG;
  }
  *out = (rc_vessel_operating_point_t){0};
  if (speed_mps == 0.0) {
    return RC_OK;
  }
  /* Eqs. 13-14 with K_T linear in J = U(1-w)/(nD) give a quadratic in n:
   * a n^2 + b n + c = 0, a > 0 and c < 0, hence exactly one positive root. */
  const double d = p->propeller_diameter_m;
  const double k = p->propellers * p->loss_factor * p->water_density_kg_m3 *
                   (1.0 - p->thrust_deduction);
  const double va = speed_mps * (1.0 - p->wake_fraction);
  const double a = k * pow(d, 4) * p->kt_intercept;
  const double b = -k * pow(d, 3) * p->kt_slope * va;
  const double c = -resistance_n(p, speed_mps);
  const double disc = b * b - 4.0 * a * c;
  if (!(a > 0.0) || !(disc >= 0.0)) {
    return RC_E_INVALID_ARG;
  }
  const double n = (-b + sqrt(disc)) / (2.0 * a);
  if (!(n > 0.0) || !isfinite(n)) {
    return RC_E_INVALID_ARG;
  }
  const double j = va / (n * d);
  /* Eq. 15: P = 2 pi n Q per propeller, Q = beta rho_w n^2 D^5 K_P. */
  const double kp = p->kp_intercept - p->kp_slope * j;
  const double power_w = 2.0 * RC_PI * p->propellers * p->loss_factor * p->water_density_kg_m3 *
                         pow(n, 3) * pow(d, 5) * kp;
  out->propeller_rps = n;
  out->advance_ratio = j;
  out->power_kw = power_w / 1000.0;
  return RC_OK;
}
