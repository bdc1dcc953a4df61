/* The eccentricity kind (kind.h): a propulsion motor whose rotor
 * eccentricity grows with the power it delivers (paper Eq. 17,
 * docs/models.md). State: the eccentricity e; parameter: alpha. A motor
 * delivers its rating until e reaches the failure eccentricity; then it has
 * failed for good and its share goes to the others. Eq. 17 is a closed-form
 * step, particle by particle. */
#include "reconf/kinds_builtin.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define AT(member) offsetof(rc_eccentricity_t, member)
#define MOTOR(member) AT(motor.member)

static const rc_kind_key_t keys[] = {
    {"rated_power_kw", "kW", "rating of the motor", RC_RANGE_NONNEG, 0.0, 1e6, 0,
     MOTOR(rated_power_kw), 1, 0},
    {"failure_eccentricity", "1", "eccentricity at which the motor fails", RC_RANGE_POSITIVE,
     1e-9, 1e6, 0, MOTOR(failure_eccentricity), 1, 0},
    {"growth_base", "1", "the 0.6 of Eq. 17", RC_RANGE_NONNEG, 0.0, 10.0, 0, MOTOR(growth_base),
     1, 0},
    {"alpha_mean", "1/kW", "mean of the prior of alpha (Eq. 21)", RC_RANGE_NONNEG, 0.0, 1e3, 0,
     AT(alpha_mean), 1, 0},
    {"alpha_sd", "1/kW", "standard deviation of the prior of alpha", RC_RANGE_NONNEG, 0.0, 1e3, 0,
     AT(alpha_sd), 1, 0},
    {"eccentricity", "1", "initial eccentricity (Eq. 19)", RC_RANGE_NONNEG, 0.0, 1e6, 0,
     AT(eccentricity), 1, 0},
    {"reading_log_sd", "1",
     "noise of an eccentricity reading: standard deviation of its log (docs/monitor.md)",
     RC_RANGE_POSITIVE, 1e-6, 10.0, 0, AT(reading_log_sd), 1, 0},
};

static const rc_kind_state_t states[] = {
    {"eccentricity", "1", AT(eccentricity), RC_READING_LOG_NORMAL, AT(reading_log_sd)},
};

static const rc_kind_param_t params[] = {
    {"alpha", "1/kW", AT(alpha_mean), AT(alpha_sd)},
};

/* The unit's motor numbers, copied out of its block (kind.h). */
static rc_motor_params_t motor_of(const rc_kind_block_t *b) {
  return rc_eccentricity_get(b).motor;
}

static double motor_value(const rc_kind_block_t *b, size_t offset) {
  return rc_kind_value(b, offsetof(rc_eccentricity_t, motor) + offset);
}

static void defaults(rc_kind_block_t *b) {
  memset(b, 0, sizeof *b);
  rc_eccentricity_t u = {.alpha_mean = 0.1, /* Eq. 21 */
                         .alpha_sd = 3e-3,
                         .eccentricity = 2e-3, /* Eq. 19, the reference's M1 */
                         .reading_log_sd = 0.05};
  rc_motor_params_default(&u.motor);
  rc_eccentricity_set(b, &u);
}

#define WORST_SD 4.0 /* priors are checked up to mean + 4 sd */

/* Eq. 17 over the mission for the unit alone at its rating or the largest
 * load, whichever is more, with a high draw of alpha: finite until it
 * fails. */
static int check(const rc_kind_block_t *b, size_t steps, double max_load, const char **why) {
  const rc_eccentricity_t unit = rc_eccentricity_get(b), *u = &unit;
  const double alpha = u->alpha_mean + WORST_SD * u->alpha_sd;
  const double power = u->motor.rated_power_kw > max_load ? u->motor.rated_power_kw : max_load;
  double e = u->eccentricity;
  for (size_t t = 0; t < steps && !rc_motor_failed(&u->motor, e); t++) {
    e = rc_motor_next_eccentricity(&u->motor, e, alpha, power, 1.0);
    if (!isfinite(e)) {
      *why = "the eccentricity overflows within the mission";
      return 0;
    }
  }
  return 1;
}

static double rating(const rc_kind_block_t *b) {
  return motor_value(b, offsetof(rc_motor_params_t, rated_power_kw));
}

/* rc_motor_failed's test, from the one number it needs: this runs per
 * particle. */
static int failed(const rc_kind_block_t *b, const double *x) {
  return x[0] >= motor_value(b, offsetof(rc_motor_params_t, failure_eccentricity));
}

static double capacity(const rc_kind_block_t *b, const double *x) {
  return failed(b, x) ? 0.0 : rating(b);
}

static void capacity_add(const rc_kind_block_t *b, const double *const *x, size_t n,
                         double *acc) {
  const double rated = rating(b);
  const double fail = motor_value(b, offsetof(rc_motor_params_t, failure_eccentricity));
  const double *e = x[0];
  for (size_t i = 0; i < n; i++) {
    acc[i] += e[i] >= fail ? 0.0 : rated;
  }
}

static void running_set(const rc_kind_block_t *b, const double *const *x, size_t n, unsigned bit,
                        unsigned *mask) {
  const double fail = motor_value(b, offsetof(rc_motor_params_t, failure_eccentricity));
  const double *e = x[0];
  for (size_t i = 0; i < n; i++) {
    mask[i] |= e[i] >= fail ? 0u : 1u << bit;
  }
}

static int wear_range(const rc_kind_block_t *b, size_t d, double *new_value,
                      double *failed_value) {
  (void)d;
  *new_value = 0.0;
  *failed_value = motor_value(b, offsetof(rc_motor_params_t, failure_eccentricity));
  return 1;
}

static double new_capacity(const rc_kind_block_t *b) {
  const double fresh = 0.0;
  return capacity(b, &fresh);
}

/* At worst every motor has failed. */
static double worst_capacity(const rc_kind_block_t *b) {
  (void)b;
  return 0.0;
}

/* Eq. 17 for every unit of every particle: the load and share the chain
 * gives (0 for a motor that is off or has failed, which then stays as it
 * is). */
static rc_status_t step(void *self, const rc_kind_block_t *const *blocks, rc_kind_step_t *s) {
  (void)self;
  for (size_t k = 0; k < s->units; k++) {
    const rc_motor_params_t p = motor_of(blocks[k]);
    double *e = s->state[k][0];
    const double *alpha = s->param[k][0], *load = s->load[k], *share = s->fraction[k];
    for (size_t i = 0; i < s->count; i++) {
      e[i] = rc_motor_next_eccentricity(&p, e[i], alpha[i], load[i], share[i]);
    }
  }
  return RC_OK;
}

static void point_step(const rc_kind_block_t *b, double *x, const double *theta, double load,
                       double fraction, int running) {
  (void)running; /* the load and share are 0 when it is off */
  const rc_motor_params_t p = motor_of(b);
  x[0] = rc_motor_next_eccentricity(&p, x[0], theta[0], load, fraction);
}

const rc_kind_t rc_kind_eccentricity = {
    .name = "eccentricity",
    .summary = "propulsion motor with eccentricity growth (Eq. 17): delivers its rating until "
               "the eccentricity reaches the failure level",
    .capacity_unit = "kW",
    .delivers = "shaft",
    .block_bytes = sizeof(rc_eccentricity_t),
    .states = sizeof states / sizeof states[0],
    .state = states,
    .params = sizeof params / sizeof params[0],
    .param = params,
    .keys = sizeof keys / sizeof keys[0],
    .key = keys,
    .defaults = defaults,
    .check = check,
    .check_keys = NULL,
    .rating = rating,
    .capacity = capacity,
    .capacity_add = capacity_add,
    .running_set = running_set,
    .failed = failed,
    .wear_range = wear_range,
    .new_capacity = new_capacity,
    .worst_capacity = worst_capacity,
    .bounded = NULL,
    .create = NULL,
    .destroy = NULL,
    .step = step,
    .point_step = point_step,
};
