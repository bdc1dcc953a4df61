#include "reconf/propulsion.h"

#include <assert.h>
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

rc_configuration_t rc_configuration_at(int index) {
  assert(index >= 0 && index < RC_CONFIGURATIONS);
  return (rc_configuration_t){.engines = (unsigned)(index / 3 + 1),
                              .motors = (unsigned)(index % 3 + 1)};
}

static int valid_units(unsigned units) { return units >= RC_UNIT1 && units <= RC_UNITS_BOTH; }

int rc_configuration_index(rc_configuration_t cfg) {
  if (!valid_units(cfg.engines) || !valid_units(cfg.motors)) {
    return -1;
  }
  return (int)((cfg.engines - 1) * 3 + (cfg.motors - 1));
}

rc_configuration_t rc_configuration_standard(void) {
  return (rc_configuration_t){.engines = RC_UNITS_BOTH, .motors = RC_UNITS_BOTH};
}

const char *rc_engines_name(unsigned engines) {
  static const char *const names[] = {"?", "E1", "E2", "E12"};
  return valid_units(engines) ? names[engines] : names[0];
}

const char *rc_motors_name(unsigned motors) {
  static const char *const names[] = {"?", "M1", "M2", "M12"};
  return valid_units(motors) ? names[motors] : names[0];
}

/* Match "<letter>1", "<letter>2" or "<letter>12" at *s, advancing it. */
static unsigned parse_units(const char **s, char letter) {
  const char *p = *s;
  if (toupper((unsigned char)*p) != letter) {
    return 0;
  }
  p++;
  unsigned units = 0;
  if (p[0] == '1' && p[1] == '2') {
    units = RC_UNITS_BOTH, p += 2;
  } else if (p[0] == '1' || p[0] == '2') {
    units = (unsigned)(p[0] - '0'), p += 1;
  }
  *s = p;
  return units;
}

static const char *skip_space(const char *s) {
  while (*s == ' ' || *s == '\t') {
    s++;
  }
  return s;
}

rc_status_t rc_configuration_parse(const char *text, rc_configuration_t *out) {
  if (text == NULL || out == NULL) {
    return RC_E_INVALID_ARG;
  }
  const char *s = skip_space(text);
  int paren = (*s == '(');
  s = skip_space(s + paren);
  unsigned engines = parse_units(&s, 'E');
  s = skip_space(s);
  if (*s != ',') {
    return RC_E_PARSE;
  }
  s = skip_space(s + 1);
  unsigned motors = parse_units(&s, 'M');
  s = skip_space(s);
  if (paren) {
    if (*s != ')') {
      return RC_E_PARSE;
    }
    s = skip_space(s + 1);
  }
  if (engines == 0 || motors == 0 || *s != '\0') {
    return RC_E_PARSE;
  }
  *out = (rc_configuration_t){.engines = engines, .motors = motors};
  return RC_OK;
}

void rc_propulsion_params_default(rc_propulsion_params_t *params) {
  assert(params != NULL);
  rc_engine_params_default(&params->engine);
  rc_motor_params_default(&params->motor);
  params->electrical = (rc_electrical_params_t){.efficiency = 0.85, .hotel_load_kw = 6.0};
}

rc_demand_t rc_propulsion_demand(const rc_propulsion_params_t *params, double motor_power_kw) {
  assert(params != NULL && params->electrical.efficiency > 0.0);
  return (rc_demand_t){
      .motor_power_kw = motor_power_kw,
      .engine_demand_kw =
          motor_power_kw / params->electrical.efficiency + params->electrical.hotel_load_kw,
  };
}

static unsigned unit_count(unsigned units) { return (units & 1u) + ((units >> 1) & 1u); }

int rc_propulsion_motors_short(const rc_propulsion_params_t *params, const rc_particles_t *set,
                               size_t i, unsigned motors, const rc_demand_t *demand) {
  assert(params != NULL && set != NULL && demand != NULL && i < set->count);
  double motor_kw = 0.0;
  for (unsigned unit = 0; unit < 2; unit++) {
    if ((motors & (1u << unit)) &&
        !rc_motor_failed(&params->motor, set->state[RC_E1 + unit][i])) {
      motor_kw += params->motor.rated_power_kw;
    }
  }
  return motor_kw < demand->motor_power_kw;
}

int rc_propulsion_is_short(const rc_propulsion_params_t *params, const rc_particles_t *set,
                           size_t i, rc_configuration_t cfg, const rc_demand_t *demand) {
  assert(params != NULL && set != NULL && demand != NULL && i < set->count);
  double engine_kw = 0.0;
  for (unsigned unit = 0; unit < 2; unit++) {
    if (cfg.engines & (1u << unit)) {
      engine_kw += rc_engine_max_power_kw(&params->engine, set->state[RC_L1 + unit][i]);
    }
  }
  return engine_kw < demand->engine_demand_kw ||
         rc_propulsion_motors_short(params, set, i, cfg.motors, demand);
}

int rc_propulsion_engines_always_meet(const rc_propulsion_params_t *params, unsigned engines,
                                      const rc_demand_t *demand) {
  assert(params != NULL && demand != NULL);
  const double worst_kw =
      rc_engine_max_power_kw(&params->engine, params->engine.max_leak_area_m2);
  return (double)unit_count(engines) * worst_kw >= demand->engine_demand_kw;
}

double rc_propulsion_risk(const rc_propulsion_params_t *params, const rc_particles_t *set,
                          rc_configuration_t cfg, const rc_demand_t *demand) {
  assert(params != NULL && set != NULL && demand != NULL);
  double short_weight = 0.0;
  double total_weight = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    total_weight += set->weight[i];
    if (rc_propulsion_is_short(params, set, i, cfg, demand)) {
      short_weight += set->weight[i];
    }
  }
  return total_weight > 0.0 ? short_weight / total_weight : 0.0;
}

struct rc_propulsion {
  rc_propulsion_params_t params;
  size_t count;
  rc_engine_integrator_t *integrator; /* length 2 * count: engine 1, then engine 2 */
  double *leak_m2;
  double *c_p;
  double *c_n;
  double *share_kw;
  unsigned char *running;
  rc_integrator_kind_t integrator_kind;
  unsigned rk4_substeps;
};

rc_propulsion_t *rc_propulsion_create(const rc_propulsion_params_t *params,
                                      size_t particle_count) {
  if (params == NULL || particle_count == 0) {
    return NULL;
  }
  rc_propulsion_t *prop = calloc(1, sizeof *prop);
  if (prop == NULL) {
    return NULL;
  }
  const size_t len = 2 * particle_count;
  prop->params = *params;
  prop->count = particle_count;
  prop->integrator_kind = RC_INTEGRATOR_CVODE;
  prop->rk4_substeps = 8;
  prop->integrator = rc_engine_integrator_create(&params->engine, len);
  prop->leak_m2 = calloc(len, sizeof(double));
  prop->c_p = calloc(len, sizeof(double));
  prop->c_n = calloc(len, sizeof(double));
  prop->share_kw = calloc(len, sizeof(double));
  prop->running = calloc(len, 1);
  if (!prop->integrator || !prop->leak_m2 || !prop->c_p || !prop->c_n || !prop->share_kw ||
      !prop->running) {
    rc_propulsion_destroy(prop);
    return NULL;
  }
  return prop;
}

void rc_propulsion_destroy(rc_propulsion_t *prop) {
  if (prop == NULL) {
    return;
  }
  rc_engine_integrator_destroy(prop->integrator);
  free(prop->leak_m2);
  free(prop->c_p);
  free(prop->c_n);
  free(prop->share_kw);
  free(prop->running);
  free(prop);
}

rc_status_t rc_propulsion_set_integrator(rc_propulsion_t *prop, rc_integrator_kind_t kind,
                                         unsigned rk4_substeps) {
  if (prop == NULL || kind > RC_INTEGRATOR_RK4 || rk4_substeps == 0) {
    return RC_E_INVALID_ARG;
  }
  prop->integrator_kind = kind;
  prop->rk4_substeps = rk4_substeps;
  return RC_OK;
}

size_t rc_propulsion_particle_count(const rc_propulsion_t *prop) {
  assert(prop != NULL);
  return prop->count;
}

const rc_propulsion_params_t *rc_propulsion_params(const rc_propulsion_t *prop) {
  assert(prop != NULL);
  return &prop->params;
}

/* Eq. 16 for both engines at once: running engines share D_t equally. The
 * new leak areas are left in prop->leak_m2 (engine 1, then engine 2). */
static rc_status_t step_engines(rc_propulsion_t *prop, const rc_particles_t *in,
                                unsigned engines, const rc_demand_t *demand) {
  const size_t n = prop->count;
  const double share_kw = demand->engine_demand_kw / (double)unit_count(engines);
  for (unsigned unit = 0; unit < 2; unit++) {
    const size_t off = unit * n;
    memcpy(prop->leak_m2 + off, in->state[RC_L1 + unit], n * sizeof(double));
    memcpy(prop->c_p + off, in->param[unit ? RC_CP2 : RC_CP1], n * sizeof(double));
    memcpy(prop->c_n + off, in->param[unit ? RC_CN2 : RC_CN1], n * sizeof(double));
    memset(prop->running + off, (engines >> unit) & 1u, n);
    for (size_t i = 0; i < n; i++) {
      prop->share_kw[off + i] = share_kw;
    }
  }
  const double duration_s = prop->params.engine.operating_hours * 3600.0;
  if (prop->integrator_kind == RC_INTEGRATOR_RK4) {
    return rc_engine_integrate_rk4(&prop->params.engine, prop->leak_m2, prop->c_p, prop->c_n,
                                   prop->share_kw, prop->running, 2 * n, duration_s,
                                   prop->rk4_substeps);
  }
  return rc_engine_integrate(prop->integrator, prop->leak_m2, prop->c_p, prop->c_n,
                             prop->share_kw, prop->running, duration_s, NULL);
}

/* Eq. 17 for both motors of every particle: the commanded motors that have
 * not failed share P_m,t equally; the others do not degrade. */
void rc_propulsion_step_motors(const rc_propulsion_params_t *params, rc_particles_t *set,
                               unsigned motors, const rc_demand_t *demand) {
  assert(params != NULL && set != NULL && demand != NULL);
  const rc_motor_params_t *mp = &params->motor;
  double *e1 = set->state[RC_E1];
  double *e2 = set->state[RC_E2];
  const double *a1 = set->param[RC_ALPHA1];
  const double *a2 = set->param[RC_ALPHA2];
  for (size_t i = 0; i < set->count; i++) {
    const int on1 = (motors & RC_UNIT1) && !rc_motor_failed(mp, e1[i]);
    const int on2 = (motors & RC_UNIT2) && !rc_motor_failed(mp, e2[i]);
    const int running = on1 + on2;
    const double phi = running ? 1.0 / running : 0.0;
    const double power_kw = running ? demand->motor_power_kw / running : 0.0;
    e1[i] = rc_motor_next_eccentricity(mp, e1[i], a1[i], on1 ? power_kw : 0.0, on1 ? phi : 0.0);
    e2[i] = rc_motor_next_eccentricity(mp, e2[i], a2[i], on2 ? power_kw : 0.0, on2 ? phi : 0.0);
  }
}

/* The leak areas step_engines left in the workspace, into `out`. */
static void put_leaks(const rc_propulsion_t *prop, rc_particles_t *out) {
  memcpy(out->state[RC_L1], prop->leak_m2, prop->count * sizeof(double));
  memcpy(out->state[RC_L2], prop->leak_m2 + prop->count, prop->count * sizeof(double));
}

rc_status_t rc_propulsion_step_engines(rc_propulsion_t *prop, rc_particles_t *set,
                                       unsigned engines, const rc_demand_t *demand) {
  if (prop == NULL || set == NULL || demand == NULL || !valid_units(engines) ||
      !isfinite(demand->engine_demand_kw) || demand->engine_demand_kw < 0.0) {
    return RC_E_INVALID_ARG;
  }
  if (set->count != prop->count) {
    return RC_E_SIZE_MISMATCH;
  }
  rc_status_t st = step_engines(prop, set, engines, demand);
  if (st != RC_OK) {
    return st;
  }
  put_leaks(prop, set);
  return RC_OK;
}

rc_status_t rc_propulsion_transition(rc_propulsion_t *prop, const rc_particles_t *in,
                                     rc_particles_t *out, rc_configuration_t cfg,
                                     const rc_demand_t *demand) {
  if (prop == NULL || in == NULL || out == NULL || demand == NULL ||
      rc_configuration_index(cfg) < 0 || !isfinite(demand->engine_demand_kw) ||
      !isfinite(demand->motor_power_kw) || demand->engine_demand_kw < 0.0 ||
      demand->motor_power_kw < 0.0) {
    return RC_E_INVALID_ARG;
  }
  if (in->count != prop->count || out->capacity < in->count) {
    return RC_E_SIZE_MISMATCH;
  }
  /* Integrate into the workspace first so a solver failure changes nothing. */
  rc_status_t st = step_engines(prop, in, cfg.engines, demand);
  if (st != RC_OK) {
    return st;
  }
  st = rc_particles_copy(out, in); /* Eq. 8: parameters and weights unchanged */
  assert(st == RC_OK);
  put_leaks(prop, out);
  rc_propulsion_step_motors(&prop->params, out, cfg.motors, demand);
  return RC_OK;
}
