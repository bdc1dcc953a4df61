/* The battery_eol kind (kind.h): a battery pack of series x parallel cells
 * whose cells age with the charge that flows through them, ProgPy's
 * BatteryElectroChemEOL (docs/kind_battery_eol.md).
 *
 * 1. The load (kW) the chain gives the pack is a cell current
 *    i = load 1000 / (V_cell series) / parallel, constant over the step.
 * 2. Per cell, over a step of T = step_hours 3600 s:
 *    qMax' = max(qMax - q_fade |i| T, 0), Ro' = Ro + wr |i| T, D' = D + wd |i| T
 *    (dqMax/dt = wq |i| with wq = -q_fade, and so on: linear in time at a
 *    constant current, so this closed form is exact, and equals ProgPy's
 *    explicit Euler at any dt; qMax is held at 0 as ProgPy's state limit).
 * 3. The pack delivers the least of its rating, the power at the largest
 *    allowed voltage sag across Ro, and its usable energy over one step; 0
 *    once qMax < qMaxThreshold (failed: InsufficientCapacity). */
#include "reconf/kinds_builtin.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define AT(member) offsetof(rc_battery_eol_t, member)

static const rc_kind_key_t keys[] = {
    {"series", "1", "cells in series (a whole number)", RC_RANGE_POSITIVE, 1.0, 1e4, 0,
     AT(series), 1, 0},
    {"parallel", "1", "strings in parallel (a whole number)", RC_RANGE_POSITIVE, 1.0, 1e4, 0,
     AT(parallel), 1, 0},
    {"cell_voltage_v", "V", "nominal cell voltage V_cell: the load's current and the energy",
     RC_RANGE_POSITIVE, 0.1, 10.0, 0, AT(cell_voltage_v), 1, 0},
    {"max_sag_v", "V", "largest allowed voltage drop across a cell's Ro (at most V_cell / 2)",
     RC_RANGE_POSITIVE, 1e-3, 5.0, 0, AT(max_sag_v), 1, 0},
    {"rated_power_kw", "kW", "the pack's power limit (its power electronics), its rating",
     RC_RANGE_POSITIVE, 1e-3, 1e6, 0, AT(rated_power_kw), 1, 0},
    {"usable_fraction", "1", "share of the cells' charge qMax one step may use",
     RC_RANGE_EFFICIENCY, 1e-3, 1.0, 0, AT(usable_fraction), 1, 0},
    {"step_hours", "h", "duration of one mission step (group-wide)", RC_RANGE_POSITIVE, 1e-6,
     1e4, 1, AT(step_hours), 1, 0},
    {"q_fade_mean", "C/C", "mean of the prior of q_fade = -wq: qMax lost per coulomb through",
     RC_RANGE_NONNEG, 0.0, 1.0, 0, AT(q_fade_mean), 1, 0},
    {"q_fade_sd", "C/C", "standard deviation of that prior", RC_RANGE_NONNEG, 0.0, 1.0, 0,
     AT(q_fade_sd), 1, 0},
    {"wr_mean", "ohm/C", "mean of the prior of wr: Ro gained per coulomb through",
     RC_RANGE_NONNEG, 0.0, 1e-2, 0, AT(wr_mean), 1, 0},
    {"wr_sd", "ohm/C", "standard deviation of that prior", RC_RANGE_NONNEG, 0.0, 1e-2, 0,
     AT(wr_sd), 1, 0},
    {"wd", "s/C", "D gained per coulomb through (D does not limit the pack here)",
     RC_RANGE_NONNEG, 0.0, 1e6, 0, AT(wd), 1, 0},
    {"qmax_c", "C", "a cell's qMax at step 0", RC_RANGE_NONNEG, 0.0, 1e7, 0, AT(qmax_c), 1, 0},
    {"ro_ohm", "ohm", "a cell's Ro at step 0", RC_RANGE_POSITIVE, 1e-6, 1e3, 0, AT(ro_ohm), 1, 0},
    {"d_s", "s", "a cell's diffusion time constant D at step 0", RC_RANGE_NONNEG, 0.0, 1e12, 0,
     AT(d_s), 1, 0},
    {"new_qmax_c", "C", "a new cell's qMax (wear 0; ProgPy's x0)", RC_RANGE_POSITIVE, 1e-3, 1e7,
     0, AT(new_qmax_c), 1, 0},
    {"qmax_threshold_c", "C", "qMaxThreshold: failed below it (below new_qmax_c)",
     RC_RANGE_POSITIVE, 1e-3, 1e7, 0, AT(qmax_threshold_c), 1, 0},
    {"reading_sd_c", "C", "noise of a qMax reading (capacity estimation, docs/monitor.md)",
     RC_RANGE_POSITIVE, 1e-6, 1e6, 0, AT(reading_sd_c), 1, 0},
};

static const rc_kind_state_t states[] = {
    {"qmax_c", "C", AT(qmax_c), RC_READING_NORMAL, AT(reading_sd_c)},
    {"ro_ohm", "ohm", AT(ro_ohm), RC_READING_NONE, 0},
    {"d_s", "s", AT(d_s), RC_READING_NONE, 0},
};

static const rc_kind_param_t params[] = {
    {"q_fade", "C/C", AT(q_fade_mean), AT(q_fade_sd)},
    {"wr", "ohm/C", AT(wr_mean), AT(wr_sd)},
};

enum { QMAX, RO, D };      /* state dimensions */
enum { Q_FADE, WR };       /* parameter dimensions */

static rc_battery_eol_t unit_of(const rc_kind_block_t *b) {
  rc_battery_eol_t u;
  memcpy(&u, b->bytes, sizeof u);
  return u;
}

/* ProgPy's numbers for one 18650 cell (x0, wq, wr, wd, qMaxThreshold);
 * the pack around them is a small electric rover's (the docs say why). */
static void defaults(rc_kind_block_t *b) {
  const rc_battery_eol_t u = {.series = 96,
                              .parallel = 20,
                              .cell_voltage_v = 3.6,
                              .max_sag_v = 0.6,
                              .rated_power_kw = 15.0,
                              .usable_fraction = 0.8,
                              .step_hours = 0.5,
                              .q_fade_mean = 1e-2, /* -wq */
                              .q_fade_sd = 1e-3,
                              .wr_mean = 1e-6,
                              .wr_sd = 1e-7,
                              .wd = 1e-2,
                              .qmax_c = 7600.0,
                              .ro_ohm = 0.117215,
                              .d_s = 7e6,
                              .new_qmax_c = 7600.0,
                              .qmax_threshold_c = 5320.0,
                              .reading_sd_c = 20.0};
  memset(b, 0, sizeof *b);
  memcpy(b->bytes, &u, sizeof u);
}

/* |i| T: the charge through one cell over a step at `load_kw`, in C. */
static double cell_charge(const rc_battery_eol_t *u, double load_kw) {
  const double current_a = load_kw * 1000.0 / (u->cell_voltage_v * u->series) / u->parallel;
  return fabs(current_a) * u->step_hours * 3600.0;
}

/* One step of one cell in closed form (exact at a constant current). */
static void age(const rc_battery_eol_t *u, double *qmax, double *ro, double *d, double q_fade,
                double wr, double load_kw) {
  const double charge = cell_charge(u, load_kw);
  const double q = *qmax - q_fade * charge;
  *qmax = q > 0.0 ? q : 0.0; /* ProgPy's state limit qMax >= 0 */
  *ro += wr * charge;
  *d += u->wd * charge;
}

static int is_failed(const rc_battery_eol_t *u, double qmax) { return qmax < u->qmax_threshold_c; }

/* The least of the rating, the power at the largest sag and the usable
 * energy over one step, in kW; 0 once failed. */
static double pack_power(const rc_battery_eol_t *u, double qmax, double ro) {
  if (is_failed(u, qmax)) {
    return 0.0;
  }
  const double cells = u->series * u->parallel;
  const double sag_kw = cells * (u->cell_voltage_v - u->max_sag_v) * u->max_sag_v / ro / 1000.0;
  const double energy_kw =
      cells * u->usable_fraction * qmax * u->cell_voltage_v / (u->step_hours * 3600.0) / 1000.0;
  double p = u->rated_power_kw;
  p = sag_kw < p ? sag_kw : p;
  return energy_kw < p ? energy_kw : p;
}

#define WORST_SD 4.0 /* priors are checked up to mean + 4 sd */

/* The mission at the rating or the largest load, with high draws of both
 * rates: every state stays finite and Ro positive. */
static int check(const rc_kind_block_t *b, size_t steps, double max_load, const char **why) {
  const rc_battery_eol_t u = unit_of(b);
  const double load = max_load > u.rated_power_kw ? max_load : u.rated_power_kw;
  double q = u.qmax_c, ro = u.ro_ohm, d = u.d_s;
  for (size_t t = 0; t < steps; t++) {
    age(&u, &q, &ro, &d, u.q_fade_mean + WORST_SD * u.q_fade_sd, u.wr_mean + WORST_SD * u.wr_sd,
        load);
  }
  *why = "the cells' Ro or D overflows within the mission";
  return isfinite(ro) && isfinite(d) && isfinite(pack_power(&u, u.new_qmax_c, ro));
}

/* Whole cell counts; a sag within the rising side of the cell's power
 * curve; a threshold below a new cell's qMax. */
static const char *check_keys(const rc_kind_block_t *b, const char **why) {
  const rc_battery_eol_t u = unit_of(b);
  if (u.series != floor(u.series)) {
    *why = "a whole number of cells in series";
    return "series";
  }
  if (u.parallel != floor(u.parallel)) {
    *why = "a whole number of strings in parallel";
    return "parallel";
  }
  if (!(u.max_sag_v <= 0.5 * u.cell_voltage_v)) {
    *why = "at most half the cell voltage: beyond it a cell delivers less power, not more";
    return "max_sag_v";
  }
  if (!(u.qmax_threshold_c < u.new_qmax_c)) {
    *why = "must be below new_qmax_c (a new cell has not failed)";
    return "qmax_threshold_c";
  }
  return NULL;
}

static double rating(const rc_kind_block_t *b) { return rc_kind_value(b, AT(rated_power_kw)); }

static double capacity(const rc_kind_block_t *b, const double *x) {
  const rc_battery_eol_t u = unit_of(b);
  return pack_power(&u, x[QMAX], x[RO]);
}

static int failed(const rc_kind_block_t *b, const double *x) {
  return x[QMAX] < rc_kind_value(b, AT(qmax_threshold_c));
}

/* qMax measures wear, as ProgPy's event state does (1 - it); Ro and D do
 * not fail a cell by themselves. */
static int wear_range(const rc_kind_block_t *b, size_t d, double *new_value,
                      double *failed_value) {
  *new_value = rc_kind_value(b, AT(new_qmax_c));
  *failed_value = rc_kind_value(b, AT(qmax_threshold_c));
  return d == QMAX;
}

/* qMax only falls and Ro only grows: the pack's step-0 state bounds it. */
static double new_capacity(const rc_kind_block_t *b) {
  const rc_battery_eol_t u = unit_of(b);
  const double q = u.qmax_c > u.new_qmax_c ? u.qmax_c : u.new_qmax_c;
  return pack_power(&u, q > u.qmax_threshold_c ? q : u.qmax_threshold_c, u.ro_ohm);
}

static double worst_capacity(const rc_kind_block_t *b) {
  (void)b;
  return 0.0; /* a failed pack */
}

/* Every pack of the group over every particle, in closed form. */
static rc_status_t step(void *work, const rc_kind_block_t *const *blocks, rc_kind_step_t *s) {
  (void)work;
  for (size_t k = 0; k < s->units; k++) {
    const rc_battery_eol_t u = unit_of(blocks[k]);
    double *q = s->state[k][QMAX], *ro = s->state[k][RO], *d = s->state[k][D];
    const double *fade = s->param[k][Q_FADE], *wr = s->param[k][WR], *load = s->load[k];
    for (size_t i = 0; i < s->count; i++) {
      age(&u, &q[i], &ro[i], &d[i], fade[i], wr[i], load[i]);
    }
  }
  return RC_OK;
}

static void point_step(const rc_kind_block_t *b, double *x, const double *theta, double load,
                       double fraction, int running) {
  (void)fraction, (void)running; /* the load is 0 when it is off */
  const rc_battery_eol_t u = unit_of(b);
  age(&u, &x[QMAX], &x[RO], &x[D], theta[Q_FADE], theta[WR], load);
}

const rc_kind_t rc_kind_battery_eol = {
    .name = "battery_eol",
    .summary = "battery pack whose cells lose capacity and gain resistance with the charge "
               "through them (ProgPy BatteryElectroChemEOL): fails when qMax < qMaxThreshold",
    .capacity_unit = "kW",
    .delivers = "electrical",
    .block_bytes = sizeof(rc_battery_eol_t),
    .states = sizeof states / sizeof states[0],
    .state = states,
    .params = sizeof params / sizeof params[0],
    .param = params,
    .keys = sizeof keys / sizeof keys[0],
    .key = keys,
    .defaults = defaults,
    .check = check,
    .check_keys = check_keys,
    .rating = rating,
    .capacity = capacity,
    .failed = failed,
    .wear_range = wear_range,
    .new_capacity = new_capacity,
    .worst_capacity = worst_capacity,
    .step = step,
    .point_step = point_step,
};
