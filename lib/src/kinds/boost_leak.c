/* The boost_leak kind (kind.h): a diesel generator whose charge air leaks
 * through a growing hole (paper Eq. 16, docs/models.md). State: the leak
 * area A; parameters: C_P and C_N. A running unit delivers up to P_max(A);
 * it never fails outright, its power falls. The group's leak ODE is
 * integrated over every particle and unit by the engine's integrator
 * (engine.h: the Dormand-Prince 5(4) pair with per-entry steps by default,
 * or one CVODE system), or RK4 when a rollout asks for it. */
#include "reconf/kinds_builtin.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#define AT(member) offsetof(rc_boost_leak_t, member)
#define ENGINE(member) AT(engine.member)

static const rc_kind_key_t keys[] = {
    {"rated_power_kw", "kW", "P_rated of the engine", RC_RANGE_POSITIVE, 1e-3, 1e6, 0,
     ENGINE(rated_power_kw), 1, 0},
    {"min_power_fraction", "1", "f: share of P_rated left with no boost", RC_RANGE_UNIT, 0.0, 1.0,
     0, ENGINE(min_power_fraction), 1, 0},
    {"critical_leak_area_m2", "m^2", "A_c in g(A) = 1 / (1 + A / A_c)", RC_RANGE_POSITIVE, 1e-9,
     10.0, 0, ENGINE(critical_leak_area_m2), 1, 0},
    {"max_leak_area_m2", "m^2", "A_L,max: the leak stops growing there", RC_RANGE_POSITIVE, 1e-9,
     10.0, 0, ENGINE(max_leak_area_m2), 1, 0},
    {"boost_pressure_pa", "Pa", "dp_rated: boost at full load with no leak", RC_RANGE_NONNEG, 0.0,
     1e7, 0, ENGINE(boost_pressure_pa), 1, 0},
    {"ambient_pressure_pa", "Pa", "p_amb", RC_RANGE_POSITIVE, 1e3, 1e7, 0,
     ENGINE(ambient_pressure_pa), 1, 0},
    {"idle_speed_rpm", "rpm", "engine speed at zero load", RC_RANGE_NONNEG, 0.0, 1e5, 0,
     ENGINE(idle_speed_rpm), 1, 0},
    {"speed_range_rpm", "rpm", "speed added from zero to full load: N = idle + range u",
     RC_RANGE_NONNEG, 0.0, 1e5, 0, ENGINE(speed_range_rpm), 1, 0},
    {"vibration_speed_rpm", "rpm", "Table 3 speeds, strictly increasing", RC_RANGE_NONNEG, 0.0,
     1e5, 0, ENGINE(vibration_speed_rpm), RC_MAX_VIBRATION_POINTS, ENGINE(vibration_points)},
    {"vibration_factor", "1", "Table 3 scaling factors f_N, one per speed", RC_RANGE_NONNEG, 0.0,
     1e3, 0, ENGINE(vibration_factor), RC_MAX_VIBRATION_POINTS, ENGINE(vibration_points)},
    {"operating_hours", "h", "engine operation integrated per step (group-wide)",
     RC_RANGE_NONNEG, 1e-6, 1e4, 1, ENGINE(operating_hours), 1, 0},
    {"rel_tol", "1", "leak integrator's relative tolerance (group-wide)", RC_RANGE_POSITIVE, 1e-12, 0.1, 1,
     ENGINE(rel_tol), 1, 0},
    {"abs_tol_m2", "m^2", "leak integrator's absolute tolerance on leak area (group-wide)", RC_RANGE_POSITIVE,
     1e-20, 1e-2, 1, ENGINE(abs_tol_m2), 1, 0},
    {"c_p_mean", "m^2/(Pa s)", "mean of the prior of C_P (Eq. 21)", RC_RANGE_NONNEG, 0.0, 1e-8, 0,
     AT(c_p_mean), 1, 0},
    {"c_p_sd", "m^2/(Pa s)", "standard deviation of the prior of C_P", RC_RANGE_NONNEG, 0.0, 1e-8,
     0, AT(c_p_sd), 1, 0},
    {"c_n_mean", "m^2/s", "mean of the prior of C_N", RC_RANGE_NONNEG, 0.0, 1e-3, 0,
     AT(c_n_mean), 1, 0},
    {"c_n_sd", "m^2/s", "standard deviation of the prior of C_N", RC_RANGE_NONNEG, 0.0, 1e-3, 0,
     AT(c_n_sd), 1, 0},
    {"leak_area_m2", "m^2", "initial leak area (Eq. 19)", RC_RANGE_NONNEG, 0.0, 10.0, 0,
     AT(leak_area_m2), 1, 0},
    {"reading_sd_m2", "m^2", "noise of a leak-area reading (docs/monitor.md)",
     RC_RANGE_POSITIVE, 1e-12, 1.0, 0, AT(reading_sd_m2), 1, 0},
};

static const rc_kind_state_t states[] = {
    {"leak_area_m2", "m^2", AT(leak_area_m2), RC_READING_NORMAL, AT(reading_sd_m2)},
};

static const rc_kind_param_t params[] = {
    {"c_p", "m^2/(Pa s)", AT(c_p_mean), AT(c_p_sd)},
    {"c_n", "m^2/s", AT(c_n_mean), AT(c_n_sd)},
};

/* One number of the unit's engine, copied out of its block (kind.h). */
static double engine_value(const rc_kind_block_t *b, size_t offset) {
  return rc_kind_value(b, offsetof(rc_boost_leak_t, engine) + offset);
}

static void defaults(rc_kind_block_t *b) {
  memset(b, 0, sizeof *b);
  rc_boost_leak_t u = {.c_p_mean = 1.4e-12, /* Eq. 21 */
                       .c_p_sd = 2e-13,
                       .c_n_mean = 1.2e-8,
                       .c_n_sd = 2e-9,
                       .leak_area_m2 = 0.0, /* Eq. 19 */
                       .reading_sd_m2 = 1e-4};
  rc_engine_params_default(&u.engine);
  rc_boost_leak_set(b, &u);
}

#define WORST_SD 4.0 /* priors are checked up to mean + 4 sd */

/* One step of the leak ODE from the initial leak and from half and just
 * below A_L,max, idle to full load, with the priors' means, high draws and
 * draws clamped to 0, all in one system as a particle set is integrated:
 * the integrator succeeds and every result is finite. */
static int check(const rc_kind_block_t *b, size_t steps, double max_load, const char **why) {
  (void)steps; /* one step tells: the ODE's extremes do not move along a mission */
  (void)max_load; /* the load is tried up to the rating, all a generator can take */
  enum { LEAKS = 3, LOADS = 4, DRAWS = 4, N = LEAKS * LOADS * DRAWS * DRAWS };
  const rc_boost_leak_t unit = rc_boost_leak_get(b), *u = &unit;
  const rc_engine_params_t *e = &u->engine;
  const double leak_at[LEAKS] = {u->leak_area_m2, 0.5 * e->max_leak_area_m2,
                                 0.99 * e->max_leak_area_m2};
  const double load_at[LOADS] = {0.0, 0.25, 0.5, 1.0};
  const double sd_at[DRAWS] = {-1.0, 0.0, 1.0, WORST_SD}; /* -1: a draw clamped to 0 */
  double leak[N], c_p[N], c_n[N], share[N];
  unsigned char running[N];
  size_t k = 0;
  for (size_t a = 0; a < LEAKS; a++) {
    for (size_t l = 0; l < LOADS; l++) {
      for (size_t p = 0; p < DRAWS; p++) {
        for (size_t n = 0; n < DRAWS; n++, k++) {
          leak[k] = leak_at[a];
          share[k] = load_at[l] * e->rated_power_kw;
          c_p[k] = sd_at[p] < 0.0 ? 0.0 : u->c_p_mean + sd_at[p] * u->c_p_sd;
          c_n[k] = sd_at[n] < 0.0 ? 0.0 : u->c_n_mean + sd_at[n] * u->c_n_sd;
          running[k] = 1;
        }
      }
    }
  }
  rc_engine_integrator_t *integ = rc_engine_integrator_create(e, 1, N);
  rc_status_t st = integ == NULL ? RC_E_SOLVER
                                 : rc_engine_integrate(integ, leak, c_p, c_n, share, running,
                                                       e->operating_hours * 3600.0, NULL);
  rc_engine_integrator_destroy(integ);
  for (k = 0; st == RC_OK && k < N; k++) {
    st = isfinite(leak[k]) ? RC_OK : RC_E_SOLVER;
  }
  if (st != RC_OK) {
    *why = "the leak ODE fails (solver failure) within one step at full load";
  }
  return st == RC_OK;
}

/* Table 3: 1 to 16 rows, speeds strictly increasing. */
static const char *check_keys(const rc_kind_block_t *b, const char **why) {
  const rc_boost_leak_t unit = rc_boost_leak_get(b);
  const rc_engine_params_t *e = &unit.engine;
  if (e->vibration_points == 0 || e->vibration_points > RC_MAX_VIBRATION_POINTS) {
    *why = "1 to 16 table rows needed";
    return "vibration_speed_rpm";
  }
  for (size_t i = 1; i < e->vibration_points; i++) {
    if (!(e->vibration_speed_rpm[i] > e->vibration_speed_rpm[i - 1])) {
      *why = "speeds must be strictly increasing";
      return "vibration_speed_rpm";
    }
  }
  return NULL;
}

static double rating(const rc_kind_block_t *b) {
  return engine_value(b, offsetof(rc_engine_params_t, rated_power_kw));
}

/* P_max(A) from the three numbers it needs: this runs per particle. */
static double max_power(const rc_kind_block_t *b, double leak_m2) {
  return rc_engine_max_power_of(engine_value(b, offsetof(rc_engine_params_t, rated_power_kw)),
                                engine_value(b, offsetof(rc_engine_params_t, min_power_fraction)),
                                engine_value(b, offsetof(rc_engine_params_t, critical_leak_area_m2)),
                                leak_m2);
}

static double max_leak(const rc_kind_block_t *b) {
  return engine_value(b, offsetof(rc_engine_params_t, max_leak_area_m2));
}

static double capacity(const rc_kind_block_t *b, const double *x) { return max_power(b, x[0]); }

/* capacity over rows, its numbers read once: rc_engine_max_power_of inlined
 * by the compiler is the same arithmetic. */
static void capacity_add(const rc_kind_block_t *b, const double *const *x, size_t n,
                         double *acc) {
  const double rated = engine_value(b, offsetof(rc_engine_params_t, rated_power_kw));
  const double f = engine_value(b, offsetof(rc_engine_params_t, min_power_fraction));
  const double critical = engine_value(b, offsetof(rc_engine_params_t, critical_leak_area_m2));
  const double *leak = x[0];
  for (size_t i = 0; i < n; i++) {
    acc[i] += rc_engine_max_power_of(rated, f, critical, leak[i]);
  }
}

static int wear_range(const rc_kind_block_t *b, size_t d, double *new_value,
                      double *failed_value) {
  (void)d;
  *new_value = 0.0;
  *failed_value = max_leak(b);
  return 1;
}

static double new_capacity(const rc_kind_block_t *b) { return max_power(b, 0.0); }

/* Running units hold their leak at A_L,max, and P_max falls with A. */
static double worst_capacity(const rc_kind_block_t *b) { return max_power(b, max_leak(b)); }

static int bounded(const rc_kind_block_t *b, const double *x) { return x[0] <= max_leak(b); }

/* The group's integrator and its vectors (units * count entries,
 * unit-major: unit k's particles at [k count, (k + 1) count)). */
typedef struct {
  rc_engine_integrator_t *integrator;
  rc_engine_params_t engine[RC_KIND_MAX_GROUP_UNITS];
  size_t units, count;
  double *leak_m2, *c_p, *c_n, *share_kw;
  unsigned char *running;
} work_t;

static void destroy(void *self) {
  work_t *w = self;
  if (w == NULL) {
    return;
  }
  rc_engine_integrator_destroy(w->integrator);
  free(w->leak_m2);
  free(w->c_p);
  free(w->c_n);
  free(w->share_kw);
  free(w->running);
  free(w);
}

static void *create(const rc_kind_block_t *const *blocks, size_t units, size_t count) {
  work_t *w = calloc(1, sizeof *w);
  if (w == NULL || units == 0 || units > RC_KIND_MAX_GROUP_UNITS) {
    free(w);
    return NULL;
  }
  for (size_t k = 0; k < units; k++) {
    w->engine[k] = rc_boost_leak_get(blocks[k]).engine;
  }
  const size_t len = units * count;
  w->units = units;
  w->count = count;
  w->integrator = rc_engine_integrator_create(w->engine, units, count);
  w->leak_m2 = calloc(len, sizeof(double));
  w->c_p = calloc(len, sizeof(double));
  w->c_n = calloc(len, sizeof(double));
  w->share_kw = calloc(len, sizeof(double));
  w->running = calloc(len, 1);
  if (!w->integrator || !w->leak_m2 || !w->c_p || !w->c_n || !w->share_kw || !w->running) {
    destroy(w);
    return NULL;
  }
  return w;
}

/* Eq. 16 for every unit of the group: the vectors are filled from the set,
 * integrated, and copied back only on success. */
static rc_status_t step(void *self, const rc_kind_block_t *const *blocks, rc_kind_step_t *s) {
  (void)blocks;
  work_t *w = self;
  const size_t n = w->count;
  if (s->count != n || s->units != w->units) {
    return RC_E_SIZE_MISMATCH;
  }
  for (size_t k = 0; k < w->units; k++) {
    const size_t off = k * n;
    memcpy(w->leak_m2 + off, s->state[k][0], n * sizeof(double));
    memcpy(w->c_p + off, s->param[k][0], n * sizeof(double));
    memcpy(w->c_n + off, s->param[k][1], n * sizeof(double));
    memcpy(w->share_kw + off, s->load[k], n * sizeof(double));
    memset(w->running + off, s->running[k], n);
  }
  const double duration_s = w->engine[0].operating_hours * 3600.0; /* group-wide */
  rc_status_t st =
      s->cheap_substeps > 0
          ? rc_engine_integrate_rk4(w->engine, w->units, w->leak_m2, w->c_p, w->c_n, w->share_kw,
                                    w->running, n, duration_s, s->cheap_substeps)
          : rc_engine_integrate(w->integrator, w->leak_m2, w->c_p, w->c_n, w->share_kw,
                                w->running, duration_s, NULL);
  for (size_t k = 0; st == RC_OK && k < w->units; k++) {
    memcpy(s->state[k][0], w->leak_m2 + k * n, n * sizeof(double));
  }
  return st;
}

/* A rollout's point estimate: RK4 with 4 substeps. */
static void point_step(const rc_kind_block_t *b, double *x, const double *theta, double load,
                       double fraction, int running) {
  (void)fraction;
  const rc_boost_leak_t unit = rc_boost_leak_get(b);
  const rc_engine_params_t *e = &unit.engine;
  const unsigned char on = (unsigned char)(running != 0);
  rc_status_t st = rc_engine_integrate_rk4(e, 1, x, &theta[0], &theta[1], &load, &on, 1,
                                           e->operating_hours * 3600.0, 4);
  (void)st; /* only invalid arguments fail, and these are not */
}

const rc_kind_t rc_kind_boost_leak = {
    .name = "boost_leak",
    .summary = "diesel generator with a boost leak (Eq. 16): capacity P_max(A) falls as the leak "
               "area A grows",
    .capacity_unit = "kW",
    .delivers = "electrical",
    .block_bytes = sizeof(rc_boost_leak_t),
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
    .capacity_add = capacity_add,
    .failed = NULL,
    .wear_range = wear_range,
    .new_capacity = new_capacity,
    .worst_capacity = worst_capacity,
    .bounded = bounded,
    .create = create,
    .destroy = destroy,
    .step = step,
    .point_step = point_step,
};
