/* The paris_crack kind (kind.h): a drive unit whose shaft grows a fatigue
 * crack by Paris' law, ProgPy's ParisLawCrackGrowth (docs/kind_paris_crack.md).
 *
 * 1. The load L (kW) the chain gives the unit is a nominal stress range
 *    dS = stress_per_kw L (MPa) per cycle; the crack of length a sees the
 *    stress-intensity range dK = Y dS sqrt(pi a) (MPa m^0.5).
 * 2. Paris' law, da/dN = c dK^m, with dN = cycles_per_hour step_hours
 *    cycles in a step at a constant load: da/dN = K a^p with K = c (Y dS
 *    sqrt(pi))^m, p = m / 2, whose closed form over N cycles is
 *    a' = a (1 + (1 - p) K a^(p - 1) N)^(1 / (1 - p)), a e^(K N) at p = 1:
 *    exact, one pow per particle (ProgPy's explicit Euler converges to it).
 *    Where it has no finite solution (p > 1: the crack runs away within the
 *    step) the crack is held at CRACK_MAX_M.
 * 3. The unit delivers its rating until a > crack_limit (CGF): then it has
 *    failed. */
#include "reconf/kinds_builtin.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define AT(member) offsetof(rc_paris_crack_t, member)

/* The longest crack a state holds: a crack that has run away (1 m: no
 * drive shaft is thicker; the unit failed long before). */
#define CRACK_MAX_M 1.0
#define PI 3.14159265358979323846

static const rc_kind_key_t keys[] = {
    {"rated_power_kw", "kW", "what the drive unit delivers until its shaft has failed",
     RC_RANGE_POSITIVE, 1e-3, 1e6, 0, AT(rated_power_kw), 1, 0},
    {"stress_per_kw", "MPa/kW", "nominal stress range dS of a cycle per kW carried",
     RC_RANGE_NONNEG, 0.0, 1e4, 0, AT(stress_per_kw), 1, 0},
    {"geometry_factor", "1", "Y in dK = Y dS sqrt(pi a)", RC_RANGE_POSITIVE, 1e-3, 10.0, 0,
     AT(geometry_factor), 1, 0},
    {"paris_m", "1", "Paris exponent m in da/dN = c dK^m", RC_RANGE_POSITIVE, 1e-2, 10.0, 0,
     AT(paris_m), 1, 0},
    {"cycles_per_hour", "1/h", "stress cycles per hour of operation (ProgPy's dndt)",
     RC_RANGE_NONNEG, 0.0, 1e9, 0, AT(cycles_per_hour), 1, 0},
    {"step_hours", "h", "duration of one mission step (group-wide)", RC_RANGE_POSITIVE, 1e-6,
     1e4, 1, AT(step_hours), 1, 0},
    {"c_mean", "m/(MPa m^0.5)^m", "mean of the prior of Paris' c (per cycle)", RC_RANGE_NONNEG,
     0.0, 1e3, 0, AT(c_mean), 1, 0},
    {"c_sd", "m/(MPa m^0.5)^m", "standard deviation of that prior", RC_RANGE_NONNEG, 0.0, 1e3, 0,
     AT(c_sd), 1, 0},
    {"crack_m", "m", "crack length at step 0", RC_RANGE_POSITIVE, 1e-9, 0.5, 0, AT(crack_m), 1,
     0},
    {"crack_limit_m", "m", "crack_limit: failed beyond it (CGF)", RC_RANGE_POSITIVE, 1e-9, 0.5, 0,
     AT(crack_limit_m), 1, 0},
    {"reading_sd_m", "m", "noise of a crack-length reading (an inspection, docs/monitor.md)",
     RC_RANGE_POSITIVE, 1e-12, 0.1, 0, AT(reading_sd_m), 1, 0},
};

static const rc_kind_state_t states[] = {
    {"crack_m", "m", AT(crack_m), RC_READING_NORMAL, AT(reading_sd_m)},
};

static const rc_kind_param_t params[] = {
    {"c", "m/(MPa m^0.5)^m", AT(c_mean), AT(c_sd)},
};

static rc_paris_crack_t unit_of(const rc_kind_block_t *b) {
  rc_paris_crack_t u;
  memcpy(&u, b->bytes, sizeof u);
  return u;
}

/* A rover's wheel drive with a steel shaft (the docs give the sources). */
static void defaults(rc_kind_block_t *b) {
  const rc_paris_crack_t u = {.rated_power_kw = 10.0,
                              .stress_per_kw = 10.0,
                              .geometry_factor = 0.73,
                              .paris_m = 3.0,
                              .cycles_per_hour = 18000.0,
                              .step_hours = 0.5,
                              .c_mean = 6.9e-12,
                              .c_sd = 1.4e-12,
                              .crack_m = 1e-3,
                              .crack_limit_m = 5e-3,
                              .reading_sd_m = 1e-4};
  memset(b, 0, sizeof *b);
  memcpy(b->bytes, &u, sizeof u);
}

/* The crack after one step at `load_kw` with Paris' c, in closed form. */
static double grow(const rc_paris_crack_t *u, double a, double c, double load_kw) {
  const double ds = u->stress_per_kw * load_kw;
  const double cycles = u->cycles_per_hour * u->step_hours;
  if (!(ds > 0.0) || !(c > 0.0) || !(cycles > 0.0) || !(a > 0.0) || a >= CRACK_MAX_M) {
    return a; /* no stress, no growth (0^m = 0) */
  }
  const double p = 0.5 * u->paris_m, q = 1.0 - p;
  /* z = N (da/dN) / a at a: the step's growth relative to the crack. */
  const double z = c * pow(u->geometry_factor * ds * sqrt(PI * a), u->paris_m) / a * cycles;
  double next;
  if (q == 0.0) {
    next = a * exp(z);
  } else if (q * z <= -1.0) {
    next = CRACK_MAX_M; /* runs away within the step */
  } else {
    next = a * exp(log1p(q * z) / q);
  }
  return isfinite(next) && next < CRACK_MAX_M ? next : CRACK_MAX_M;
}

static int is_failed(double limit, double a) { return a > limit; }

#define WORST_SD 4.0 /* priors are checked up to mean + 4 sd */

/* The mission at the rating or the largest load with a high draw of c: the
 * crack stays finite (it is held at CRACK_MAX_M at worst) and dK too. */
static int check(const rc_kind_block_t *b, size_t steps, double max_load, const char **why) {
  const rc_paris_crack_t u = unit_of(b);
  const double load = max_load > u.rated_power_kw ? max_load : u.rated_power_kw;
  const double dk = u.geometry_factor * u.stress_per_kw * load * sqrt(PI * CRACK_MAX_M);
  double a = u.crack_m;
  for (size_t t = 0; t < steps && !is_failed(u.crack_limit_m, a); t++) {
    a = grow(&u, a, u.c_mean + WORST_SD * u.c_sd, load);
  }
  *why = "the stress intensity overflows at the largest load";
  return isfinite(a) && isfinite(pow(dk, u.paris_m));
}

static double rating(const rc_kind_block_t *b) { return rc_kind_value(b, AT(rated_power_kw)); }

static int failed(const rc_kind_block_t *b, const double *x) {
  return is_failed(rc_kind_value(b, AT(crack_limit_m)), x[0]);
}

static double capacity(const rc_kind_block_t *b, const double *x) {
  return failed(b, x) ? 0.0 : rating(b);
}

static void capacity_add(const rc_kind_block_t *b, const double *const *x, size_t n,
                         double *acc) {
  const double rated = rating(b), limit = rc_kind_value(b, AT(crack_limit_m));
  const double *a = x[0];
  for (size_t i = 0; i < n; i++) {
    acc[i] += is_failed(limit, a[i]) ? 0.0 : rated;
  }
}

static void running_set(const rc_kind_block_t *b, const double *const *x, size_t n, unsigned bit,
                        unsigned *mask) {
  const double limit = rc_kind_value(b, AT(crack_limit_m));
  const double *a = x[0];
  for (size_t i = 0; i < n; i++) {
    mask[i] |= is_failed(limit, a[i]) ? 0u : 1u << bit;
  }
}

/* Wear a / crack_limit: 0 without a crack, 1 at the limit (ProgPy's event
 * state is 1 - it). */
static int wear_range(const rc_kind_block_t *b, size_t d, double *new_value,
                      double *failed_value) {
  (void)d;
  *new_value = 0.0;
  *failed_value = rc_kind_value(b, AT(crack_limit_m));
  return 1;
}

static double new_capacity(const rc_kind_block_t *b) { return rating(b); }

static double worst_capacity(const rc_kind_block_t *b) {
  (void)b;
  return 0.0; /* every shaft has failed */
}

/* Every unit of the group over every particle, in closed form. */
static rc_status_t step(void *work, const rc_kind_block_t *const *blocks, rc_kind_step_t *s) {
  (void)work;
  for (size_t k = 0; k < s->units; k++) {
    const rc_paris_crack_t u = unit_of(blocks[k]);
    double *a = s->state[k][0];
    const double *c = s->param[k][0], *load = s->load[k];
    for (size_t i = 0; i < s->count; i++) {
      a[i] = grow(&u, a[i], c[i], load[i]);
    }
  }
  return RC_OK;
}

static void point_step(const rc_kind_block_t *b, double *x, const double *theta, double load,
                       double fraction, int running) {
  (void)fraction, (void)running; /* the load is 0 when it is off */
  const rc_paris_crack_t u = unit_of(b);
  x[0] = grow(&u, x[0], theta[0], load);
}

const rc_kind_t rc_kind_paris_crack = {
    .name = "paris_crack",
    .summary = "drive unit whose shaft grows a fatigue crack by Paris' law (ProgPy "
               "ParisLawCrackGrowth): delivers its rating until the crack passes its limit",
    .capacity_unit = "kW",
    .delivers = "shaft",
    .block_bytes = sizeof(rc_paris_crack_t),
    .states = sizeof states / sizeof states[0],
    .state = states,
    .params = sizeof params / sizeof params[0],
    .param = params,
    .keys = sizeof keys / sizeof keys[0],
    .key = keys,
    .defaults = defaults,
    .check = check,
    .rating = rating,
    .capacity = capacity,
    .capacity_add = capacity_add,
    .running_set = running_set,
    .failed = failed,
    .wear_range = wear_range,
    .new_capacity = new_capacity,
    .worst_capacity = worst_capacity,
    .step = step,
    .point_step = point_step,
};
