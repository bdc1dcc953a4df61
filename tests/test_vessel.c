/* Vessel model (reconf/vessel.h): steady-state thrust balance, Eqs. 10-15.
 * Expected values come from the formulas of the reference scenario written
 * out here, solved by bisection rather than by the library's quadratic. */
#include "unit.h"

#include "reconf/vessel.h"

/* Table 1 and the page's propeller coefficients, typed from the page. */
#define T_D 0.2
#define CF_CR 0.0043
#define C_AIR 0.8
#define A_T 9.0
#define S_WET 100.0
#define RHO_W 1023.0
#define RHO_AIR 1.225
#define D_PROP 1.4
#define W_WAKE 0.1

/* R_ship = 0.5 (C_F + C_R) rho_w U^2 S + 0.5 C_air rho_air U^2 A_T (Eqs. 11-12). */
static double resistance_n(const rc_vessel_params_t *p, double u) {
  return 0.5 * p->water_resistance_coeff * p->water_density_kg_m3 * u * u * p->wetted_area_m2 +
         0.5 * p->air_resistance_coeff * p->air_density_kg_m3 * u * u * p->frontal_area_m2;
}

/* Total thrust of all propellers at n rps, Eq. 13. */
static double thrust_n(const rc_vessel_params_t *p, double u, double n) {
  const double d = p->propeller_diameter_m;
  const double j = u * (1.0 - p->wake_fraction) / (n * d);
  const double kt = p->kt_intercept - p->kt_slope * j;
  return p->propellers * p->loss_factor * p->water_density_kg_m3 * n * n * pow(d, 4) * kt;
}

/* Positive root of T(n)(1 - t_d) - R = 0 by bisection (the balance is
 * increasing in n for n > 0, negative near 0 and positive for large n). */
static double reference_rps(const rc_vessel_params_t *p, double u) {
  const double r = resistance_n(p, u);
  double lo = 1e-9, hi = 1.0;
  while (thrust_n(p, u, hi) * (1.0 - p->thrust_deduction) < r) {
    hi *= 2.0;
  }
  for (int i = 0; i < 200; i++) {
    double mid = 0.5 * (lo + hi);
    if (thrust_n(p, u, mid) * (1.0 - p->thrust_deduction) < r) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

/* Eq. 15 generalised to any number of propellers: P = 2 pi n Q per propeller. */
static double reference_power_kw(const rc_vessel_params_t *p, double u) {
  const double n = reference_rps(p, u);
  const double d = p->propeller_diameter_m;
  const double j = u * (1.0 - p->wake_fraction) / (n * d);
  const double kp = p->kp_intercept - p->kp_slope * j;
  return 2.0 * UNIT_PI * p->propellers * p->loss_factor * p->water_density_kg_m3 * pow(n, 3) *
         pow(d, 5) * kp / 1000.0;
}

static rc_vessel_operating_point_t solve(const rc_vessel_params_t *p, double u) {
  rc_vessel_operating_point_t op;
  assert_int_equal(rc_vessel_operating_point(p, u, &op), RC_OK);
  return op;
}

static void default_params_are_table_1(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  assert_true(p.mass_kg == 145000.0);
  assert_true(p.thrust_deduction == T_D);
  assert_true(p.water_resistance_coeff == CF_CR);
  assert_true(p.air_resistance_coeff == C_AIR);
  assert_true(p.frontal_area_m2 == A_T);
  assert_true(p.wetted_area_m2 == S_WET);
  assert_true(p.water_density_kg_m3 == RHO_W);
  assert_true(p.air_density_kg_m3 == RHO_AIR);
  assert_true(p.loss_factor == 1.0);
  assert_true(p.propeller_diameter_m == D_PROP);
  assert_true(p.wake_fraction == W_WAKE);
  assert_true(p.propellers == 2.0);
  assert_true(p.kt_intercept == 0.4 && p.kt_slope == 0.364);
  assert_true(p.kp_intercept == 0.06 && p.kp_slope == 0.0545);
}

static void power_at_5_mps_is_about_33_1_kw(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  rc_vessel_operating_point_t op = solve(&p, 5.0);
  assert_close(op.power_kw, 33.1, 0.0, 0.05);
  assert_close(op.power_kw, reference_power_kw(&p, 5.0), 1e-10, 0.0);
}

static void power_at_7_mps_is_about_91_0_kw(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  rc_vessel_operating_point_t op = solve(&p, 7.0);
  assert_close(op.power_kw, 91.0, 0.0, 0.05);
  assert_close(op.power_kw, reference_power_kw(&p, 7.0), 1e-10, 0.0);
}

static void advance_ratio_is_about_0_905_at_every_speed(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  /* With n = U(1-w)/(J D) the balance becomes c J^2 + 0.364 J - 0.4 = 0,
   * c = R/U^2 / (2 rho_w D^2 (1-t_d)(1-w)^2): J does not depend on U. */
  const double r_per_u2 = 0.5 * CF_CR * RHO_W * S_WET + 0.5 * C_AIR * RHO_AIR * A_T;
  const double c =
      r_per_u2 / (2.0 * RHO_W * D_PROP * D_PROP * (1 - T_D) * (1 - W_WAKE) * (1 - W_WAKE));
  const double j_expected = (-0.364 + sqrt(0.364 * 0.364 + 4.0 * c * 0.4)) / (2.0 * c);
  assert_close(j_expected, 0.905, 0.0, 0.0005);
  for (double u = 0.25; u <= 15.0; u += 0.25) {
    rc_vessel_operating_point_t op = solve(&p, u);
    assert_close(op.advance_ratio, j_expected, 1e-12, 0.0);
    assert_close(op.advance_ratio, u * (1 - W_WAKE) / (op.propeller_rps * D_PROP), 1e-14, 0.0);
  }
}

static void thrust_balance_holds_at_returned_propeller_speed(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  const double speeds[] = {0.1, 1.0, 4.2, 5.0, 6.1, 7.0, 12.0};
  for (size_t i = 0; i < sizeof speeds / sizeof speeds[0]; i++) {
    const double u = speeds[i];
    rc_vessel_operating_point_t op = solve(&p, u);
    assert_true(op.propeller_rps > 0.0);
    /* T = 2 rho_w n^2 D^4 K_T with the page's numbers, R from Eqs. 11-12. */
    const double n = op.propeller_rps;
    const double j = u * (1 - W_WAKE) / (n * D_PROP);
    const double t = 2.0 * RHO_W * n * n * pow(D_PROP, 4) * (0.4 - 0.364 * j);
    const double r = 0.5 * CF_CR * RHO_W * u * u * S_WET + 0.5 * C_AIR * RHO_AIR * u * u * A_T;
    assert_close(t * (1 - T_D), r, 1e-11, 0.0);
    assert_close(n, reference_rps(&p, u), 1e-11, 0.0);
    /* Eq. 15 at the returned point. */
    const double power_kw =
        4.0 * UNIT_PI * RHO_W * pow(n, 3) * pow(D_PROP, 5) * (0.06 - 0.0545 * j) / 1000.0;
    assert_close(op.power_kw, power_kw, 1e-12, 0.0);
  }
}

static void power_grows_with_the_cube_of_speed(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  const double p1 = solve(&p, 3.0).power_kw;
  assert_close(solve(&p, 6.0).power_kw, 8.0 * p1, 1e-12, 0.0);
  assert_close(solve(&p, 1.5).power_kw, p1 / 8.0, 1e-12, 0.0);
}

static void other_parameters_follow_the_same_balance(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  p.propellers = 3.0;
  p.loss_factor = 0.9;
  p.thrust_deduction = 0.15;
  p.wake_fraction = 0.2;
  p.propeller_diameter_m = 1.1;
  p.water_resistance_coeff = 0.006;
  p.air_density_kg_m3 = 1.3;
  p.kt_intercept = 0.45;
  p.kt_slope = 0.3;
  p.kp_intercept = 0.07;
  p.kp_slope = 0.05;
  for (double u = 1.0; u <= 9.0; u += 2.0) {
    rc_vessel_operating_point_t op = solve(&p, u);
    assert_close(op.propeller_rps, reference_rps(&p, u), 1e-11, 0.0);
    assert_close(op.power_kw, reference_power_kw(&p, u), 1e-10, 0.0);
    assert_close(thrust_n(&p, u, op.propeller_rps) * (1 - p.thrust_deduction),
                 resistance_n(&p, u), 1e-11, 0.0);
  }
}

static void zero_speed_gives_zero_power(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  rc_vessel_operating_point_t op = {.propeller_rps = 1, .advance_ratio = 1, .power_kw = 1};
  assert_int_equal(rc_vessel_operating_point(&p, 0.0, &op), RC_OK);
  assert_true(op.power_kw == 0.0);
  assert_true(op.propeller_rps == 0.0);
  assert_true(op.advance_ratio == 0.0);
}

static void negative_and_non_finite_speeds_are_rejected(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  rc_vessel_operating_point_t op;
  const double bad[] = {-1.0, -1e-300, NAN, INFINITY, -INFINITY};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    assert_int_equal(rc_vessel_operating_point(&p, bad[i], &op), RC_E_INVALID_ARG);
  }
}

static void null_pointers_are_rejected(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  rc_vessel_operating_point_t op;
  assert_int_equal(rc_vessel_operating_point(NULL, 5.0, &op), RC_E_INVALID_ARG);
  assert_int_equal(rc_vessel_operating_point(&p, 5.0, NULL), RC_E_INVALID_ARG);
}

static void parameters_without_positive_root_are_rejected(void **state) {
  (void)state;
  rc_vessel_params_t p;
  rc_vessel_params_default(&p);
  p.kt_intercept = 0.0; /* K_T <= 0 for every n > 0: no thrust at all */
  rc_vessel_operating_point_t op;
  assert_int_equal(rc_vessel_operating_point(&p, 5.0, &op), RC_E_INVALID_ARG);
  p.kt_intercept = -0.1;
  assert_int_equal(rc_vessel_operating_point(&p, 5.0, &op), RC_E_INVALID_ARG);
  /* an undefined wake fraction: no root to compare; a resistance so large
   * that the root overflows: no finite propeller speed */
  rc_vessel_params_default(&p);
  p.wake_fraction = NAN;
  assert_int_equal(rc_vessel_operating_point(&p, 5.0, &op), RC_E_INVALID_ARG);
  rc_vessel_params_default(&p);
  p.water_resistance_coeff = 1e300;
  assert_int_equal(rc_vessel_operating_point(&p, 5.0, &op), RC_E_INVALID_ARG);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(default_params_are_table_1),
      cmocka_unit_test(power_at_5_mps_is_about_33_1_kw),
      cmocka_unit_test(power_at_7_mps_is_about_91_0_kw),
      cmocka_unit_test(advance_ratio_is_about_0_905_at_every_speed),
      cmocka_unit_test(thrust_balance_holds_at_returned_propeller_speed),
      cmocka_unit_test(power_grows_with_the_cube_of_speed),
      cmocka_unit_test(other_parameters_follow_the_same_balance),
      cmocka_unit_test(zero_speed_gives_zero_power),
      cmocka_unit_test(negative_and_non_finite_speeds_are_rejected),
      cmocka_unit_test(null_pointers_are_rejected),
      cmocka_unit_test(parameters_without_positive_root_are_rejected),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
