#include "reconf/motor.h"

#include <assert.h>
#include <stddef.h>

void rc_motor_params_default(rc_motor_params_t *p) {
  assert(p != NULL);
  *p = (rc_motor_params_t){
      .rated_power_kw = 35.0,
      .failure_eccentricity = 10.0,
      .growth_base = 0.6,
  };
}

int rc_motor_failed(const rc_motor_params_t *p, double e) {
  assert(p != NULL);
  return e >= p->failure_eccentricity;
}

double rc_motor_next_eccentricity(const rc_motor_params_t *p, double e, double alpha,
                                  double power_kw, double phi) {
  assert(p != NULL && phi >= 0.0 && phi <= 1.0);
  const double load = alpha * power_kw;
  const double grown = (load > 1.0 ? load : 1.0) * (p->growth_base + phi) * e; /* Eq. 17 */
  return grown > e ? grown : e;
}
