/* linear_wear: a unit kind written outside reconf (docs/kinds.md shows this
 * file). A unit wears in proportion to the energy it delivers, w' = w +
 * rate * load * hours / 1000 (rate per MWh), delivers rated * (1 - w / 2)
 * while w < 1 and has failed at w = 1. One state (w), one parameter (rate,
 * with a normal prior), six keys. A unit's numbers are copied out of its
 * block (unit_of), never read through a cast pointer (reconf/kind.h). */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include <reconf/kind.h>

#include "linear_wear_kind.h"

typedef struct {
  double rated_kw;   /* what a new unit delivers */
  double hours;      /* operation per mission step */
  double rate_mean;  /* prior of the wear rate, per MWh */
  double rate_sd;
  double wear;       /* w at step 0 */
  double reading_sd; /* noise of a wear reading */
} linear_wear_t;

#define AT(member) offsetof(linear_wear_t, member)

static const rc_kind_key_t keys[] = {
    {"rated_power_kw", "kW", "power of a new unit", RC_RANGE_POSITIVE, 1e-3, 1e6, 0,
     AT(rated_kw), 1, 0},
    {"hours_per_step", "h", "operation per mission step", RC_RANGE_POSITIVE, 1e-6, 1e4, 0,
     AT(hours), 1, 0},
    {"rate_mean", "1/MWh", "mean of the prior of the wear rate", RC_RANGE_NONNEG, 0.0, 1e3, 0,
     AT(rate_mean), 1, 0},
    {"rate_sd", "1/MWh", "standard deviation of that prior", RC_RANGE_NONNEG, 0.0, 1e3, 0,
     AT(rate_sd), 1, 0},
    {"wear", "1", "wear at step 0", RC_RANGE_UNIT, 0.0, 1.0, 0, AT(wear), 1, 0},
    {"reading_sd", "1", "noise of a wear reading", RC_RANGE_POSITIVE, 1e-9, 1.0, 0,
     AT(reading_sd), 1, 0},
};
static const rc_kind_state_t states[] = {
    {"wear", "1", AT(wear), RC_READING_NORMAL, AT(reading_sd)},
};
static const rc_kind_param_t params[] = {
    {"rate", "1/MWh", AT(rate_mean), AT(rate_sd)},
};

static linear_wear_t unit_of(const rc_kind_block_t *b) {
  linear_wear_t u;
  memcpy(&u, b->bytes, sizeof u);
  return u;
}

static void defaults(rc_kind_block_t *b) {
  const linear_wear_t u = {35.0, 3.5, 2.0, 0.2, 0.0, 0.01};
  memset(b, 0, sizeof *b);
  memcpy(b->bytes, &u, sizeof u);
}

static double next_wear(const linear_wear_t *u, double w, double rate, double load_kw) {
  return w + rate * load_kw * u->hours / 1000.0;
}

/* Over the mission at its rating or the most it may carry, with a high
 * rate: the wear stays finite. */
static int check(const rc_kind_block_t *b, size_t steps, double max_load, const char **why) {
  const linear_wear_t u = unit_of(b);
  const double load = max_load > u.rated_kw ? max_load : u.rated_kw;
  double w = u.wear;
  for (size_t t = 0; t < steps; t++) {
    w = next_wear(&u, w, u.rate_mean + 4.0 * u.rate_sd, load);
  }
  *why = "the wear overflows within the mission";
  return isfinite(w);
}

static double rating(const rc_kind_block_t *b) { return rc_kind_value(b, AT(rated_kw)); }

static int failed(const rc_kind_block_t *b, const double *x) {
  (void)b;
  return x[0] >= 1.0;
}

static double capacity(const rc_kind_block_t *b, const double *x) {
  return failed(b, x) ? 0.0 : rating(b) * (1.0 - 0.5 * x[0]);
}

static int wear_range(const rc_kind_block_t *b, size_t d, double *fresh, double *worn) {
  (void)b, (void)d;
  *fresh = 0.0;
  *worn = 1.0;
  return 1;
}

static double new_capacity(const rc_kind_block_t *b) { return rating(b); }

static double worst_capacity(const rc_kind_block_t *b) {
  (void)b;
  return 0.0; /* every unit failed */
}

/* Every unit of the group over every particle, in closed form. */
static rc_status_t step(void *work, const rc_kind_block_t *const *blocks, rc_kind_step_t *s) {
  (void)work;
  for (size_t k = 0; k < s->units; k++) {
    const linear_wear_t u = unit_of(blocks[k]);
    for (size_t i = 0; i < s->count; i++) {
      s->state[k][0][i] = next_wear(&u, s->state[k][0][i], s->param[k][0][i], s->load[k][i]);
    }
  }
  return RC_OK;
}

static void point_step(const rc_kind_block_t *b, double *x, const double *theta, double load,
                       double fraction, int running) {
  (void)fraction, (void)running;
  const linear_wear_t u = unit_of(b);
  x[0] = next_wear(&u, x[0], theta[0], load);
}

const rc_kind_t linear_wear_kind = {
    .name = "linear_wear",
    .summary = "a unit that wears in proportion to the energy it delivers",
    .capacity_unit = "kW",
    .delivers = "shaft",
    .block_bytes = sizeof(linear_wear_t),
    .states = 1,
    .state = states,
    .params = 1,
    .param = params,
    .keys = sizeof keys / sizeof keys[0],
    .key = keys,
    .defaults = defaults,
    .check = check,
    .rating = rating,
    .capacity = capacity,
    .failed = failed,
    .wear_range = wear_range,
    .new_capacity = new_capacity,
    .worst_capacity = worst_capacity,
    .step = step,
    .point_step = point_step,
};
