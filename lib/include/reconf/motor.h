/* Propulsion motor with the eccentricity failure mode (paper Eq. 17). */
#ifndef RECONF_MOTOR_H
#define RECONF_MOTOR_H

typedef struct {
  double rated_power_kw;       /* a motor delivers at most this much */
  double failure_eccentricity; /* e >= this: the motor has failed for good */
  double growth_base;          /* the 0.6 of Eq. 17 */
} rc_motor_params_t;

/* The reference scenario's values. */
void rc_motor_params_default(rc_motor_params_t *params);

/* Non-zero when eccentricity `e` means the motor has failed. */
int rc_motor_failed(const rc_motor_params_t *p, double e);

/* Eq. 17: eccentricity after one step for a motor delivering `power_kw`
 * (kW) with share `phi` of the total motor power (0.5 shared, 1 alone,
 * 0 off or failed) and growth parameter `alpha` (per kW). Never decreases. */
double rc_motor_next_eccentricity(const rc_motor_params_t *p, double e, double alpha,
                                  double power_kw, double phi);

#endif
