/* The power chain (powerchain.h). Every group is a stage that carries the
 * whole power flowing through it: generator groups D_t, motor groups P.
 * 1. Demand: D_t = P / eta + hotel (the electrical chain).
 * 2. Sharing: the running units of a group (for motors, those not failed)
 *    share the group's demand in proportion to their rated power, the
 *    fraction r_u / sum r computed first so that equal ratings split
 *    exactly in halves, thirds, ...
 * 3. Transition: each generator group's leak ODE (Eq. 16) is integrated by
 *    CVODE over all its particles and units as one vector; motors follow
 *    Eq. 17 particle by particle. A group's states depend only on its own
 *    subsets, which is what the planner's history sharing relies on.
 * 4. Shortfall: a group is short when its running units cannot carry its
 *    demand at the end of the step (Eqs. 3, 9).
 * 5. Uncertain demand: at an uncertain step (rc_mission_step_uncertain: a
 *    speed standard deviation or sea states), each particle carries its own
 *    drawn demand (demand.h) through steps 2 to 4; at any other step every
 *    particle carries the step's demand and the code is exactly the one for
 *    a known mission. */
#include "reconf/powerchain.h"

#include "reconf/demand.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

_Static_assert(RC_ENGINE_MAX_BLOCKS == RC_MAX_GROUP_UNITS, "one integrator block per unit");

rc_demand_t rc_powerchain_demand(const rc_system_t *sys, double motor_power_kw) {
  assert(sys != NULL && sys->electrical.efficiency > 0.0);
  return (rc_demand_t){
      .motor_power_kw = motor_power_kw,
      .electrical_demand_kw =
          motor_power_kw / sys->electrical.efficiency + sys->electrical.hotel_load_kw,
  };
}

static int is_generator(const rc_system_t *sys, size_t group) {
  return sys->group[group].kind == RC_KIND_BOOST_LEAK;
}

double rc_powerchain_group_demand_kw(const rc_system_t *sys, size_t group,
                                     const rc_demand_t *demand) {
  assert(sys != NULL && group < sys->groups && demand != NULL);
  return is_generator(sys, group) ? demand->electrical_demand_kw : demand->motor_power_kw;
}

/* The power a running unit of kind `kind` can deliver at state `x`: P_max(A)
 * for a generator, the rating for a motor that has not failed. */
static double unit_capacity_kw(rc_model_kind_t kind, const rc_unit_t *u, double x) {
  if (kind == RC_KIND_BOOST_LEAK) {
    return rc_engine_max_power_kw(&u->engine, x);
  }
  return rc_motor_failed(&u->motor, x) ? 0.0 : u->motor.rated_power_kw;
}

/* The power group `group` can carry with `subset` running at the states of
 * particle i of `state` (an array per state dimension). */
static double group_capacity_kw(const rc_system_t *sys, const double *const *state, size_t i,
                                size_t group, unsigned subset) {
  const rc_group_t *grp = &sys->group[group];
  double kw = 0.0;
  for (size_t k = 0; k < grp->units; k++) {
    if ((subset >> k) & 1u) {
      const rc_unit_t *u = &sys->unit[grp->first_unit + k];
      kw += unit_capacity_kw(grp->kind, u, state[u->state_dim][i]);
    }
  }
  return kw;
}

/* The same for a point estimate: `point` holds one value per state dimension. */
static double point_capacity_kw(const rc_system_t *sys, const double *point, size_t group,
                                unsigned subset) {
  const rc_group_t *grp = &sys->group[group];
  double kw = 0.0;
  for (size_t k = 0; k < grp->units; k++) {
    if ((subset >> k) & 1u) {
      const rc_unit_t *u = &sys->unit[grp->first_unit + k];
      kw += unit_capacity_kw(grp->kind, u, point[u->state_dim]);
    }
  }
  return kw;
}

double rc_powerchain_group_capacity_kw(const rc_system_t *sys, const rc_particles_t *set, size_t i,
                                       size_t group, unsigned subset) {
  assert(sys != NULL && set != NULL && i < set->count && group < sys->groups);
  return group_capacity_kw(sys, (const double *const *)set->state, i, group, subset);
}

int rc_powerchain_group_short(const rc_system_t *sys, const rc_particles_t *set, size_t i,
                              size_t group, unsigned subset, const rc_demand_t *demand) {
  assert(sys != NULL && set != NULL && demand != NULL && i < set->count && group < sys->groups);
  const double *const *state = (const double *const *)set->state;
  return group_capacity_kw(sys, state, i, group, subset) <
         rc_powerchain_group_demand_kw(sys, group, demand);
}

int rc_powerchain_is_short(const rc_system_t *sys, const rc_particles_t *set, size_t i, size_t c,
                           const rc_demand_t *demand) {
  assert(sys != NULL && c < sys->configurations);
  for (size_t g = 0; g < sys->groups; g++) {
    if (rc_powerchain_group_short(sys, set, i, g, sys->configuration[c].subset[g], demand)) {
      return 1;
    }
  }
  return 0;
}

int rc_powerchain_group_always_meets(const rc_system_t *sys, size_t group, unsigned subset,
                                     const rc_demand_t *demand) {
  assert(sys != NULL && group < sys->groups && demand != NULL);
  const rc_group_t *grp = &sys->group[group];
  double worst_kw = 0.0; /* motors: every one failed */
  if (grp->kind == RC_KIND_BOOST_LEAK) {
    for (size_t k = 0; k < grp->units; k++) {
      if ((subset >> k) & 1u) {
        const rc_engine_params_t *e = &sys->unit[grp->first_unit + k].engine;
        worst_kw += rc_engine_max_power_kw(e, e->max_leak_area_m2);
      }
    }
  }
  return worst_kw >= rc_powerchain_group_demand_kw(sys, group, demand);
}

int rc_powerchain_step_can_be_met(const rc_system_t *sys, size_t step, const rc_demand_t *demand) {
  assert(sys != NULL && demand != NULL);
  const double fresh[RC_MAX_STATE_DIM] = {0.0}; /* no leak, no eccentricity */
  for (size_t c = 0; c < sys->configurations; c++) {
    int met = rc_system_allowed(sys, c, step);
    for (size_t g = 0; met && g < sys->groups; g++) {
      met = point_capacity_kw(sys, fresh, g, sys->configuration[c].subset[g]) >=
            rc_powerchain_group_demand_kw(sys, g, demand);
    }
    if (met) {
      return 1;
    }
  }
  return 0;
}

double rc_powerchain_risk(const rc_system_t *sys, const rc_particles_t *set, size_t c,
                          const rc_demand_t *demand) {
  assert(sys != NULL && set != NULL && demand != NULL);
  double short_weight = 0.0;
  double total_weight = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    total_weight += set->weight[i];
    if (rc_powerchain_is_short(sys, set, i, c, demand)) {
      short_weight += set->weight[i];
    }
  }
  return total_weight > 0.0 ? short_weight / total_weight : 0.0;
}

double rc_powerchain_unit_wear(const rc_system_t *sys, size_t unit, double state) {
  assert(sys != NULL && unit < sys->units);
  const rc_unit_t *u = &sys->unit[unit];
  return is_generator(sys, u->group) ? state / u->engine.max_leak_area_m2
                                     : state / u->motor.failure_eccentricity;
}

/* --- The workspace --- */

/* One generator group's integrator and its vectors (units * n entries,
 * unit-major: unit k's particles at [k n, (k + 1) n)). */
typedef struct {
  rc_engine_integrator_t *integrator;
  double *leak_m2;
  double *c_p;
  double *c_n;
  double *share_kw;
  unsigned char *running;
} generator_work_t;

struct rc_powerchain {
  rc_system_t sys;
  size_t count;
  generator_work_t gen[RC_MAX_GROUPS];
  rc_engine_params_t unit_engine[RC_MAX_GROUPS][RC_MAX_GROUP_UNITS];
  rc_integrator_kind_t integrator_kind;
  unsigned rk4_substeps;
  rc_constraints_t constraints; /* the system's reconfiguration rules */
  double *drawn_electrical_kw; /* each particle's D_t at an uncertain step */
  double *drawn_motor_kw;      /* and its P */
};

static void free_generator(generator_work_t *w) {
  rc_engine_integrator_destroy(w->integrator);
  free(w->leak_m2);
  free(w->c_p);
  free(w->c_n);
  free(w->share_kw);
  free(w->running);
  memset(w, 0, sizeof *w);
}

static int alloc_generator(rc_powerchain_t *pc, size_t g) {
  const rc_group_t *grp = &pc->sys.group[g];
  for (size_t k = 0; k < grp->units; k++) {
    pc->unit_engine[g][k] = pc->sys.unit[grp->first_unit + k].engine;
  }
  generator_work_t *w = &pc->gen[g];
  const size_t len = grp->units * pc->count;
  w->integrator = rc_engine_integrator_create(pc->unit_engine[g], grp->units, pc->count);
  w->leak_m2 = calloc(len, sizeof(double));
  w->c_p = calloc(len, sizeof(double));
  w->c_n = calloc(len, sizeof(double));
  w->share_kw = calloc(len, sizeof(double));
  w->running = calloc(len, 1);
  return w->integrator && w->leak_m2 && w->c_p && w->c_n && w->share_kw && w->running;
}

rc_powerchain_t *rc_powerchain_create(const rc_system_t *sys, size_t particle_count) {
  if (sys == NULL || particle_count == 0 || particle_count > RC_MAX_PARTICLES ||
      sys->groups == 0 || sys->groups > RC_MAX_GROUPS) {
    return NULL;
  }
  rc_powerchain_t *pc = calloc(1, sizeof *pc);
  if (pc == NULL) {
    return NULL;
  }
  pc->sys = *sys;
  pc->count = particle_count;
  pc->integrator_kind = RC_INTEGRATOR_CVODE;
  pc->rk4_substeps = 8;
  rc_constraints_from_system(&pc->constraints, sys);
  pc->drawn_electrical_kw = calloc(particle_count, sizeof(double));
  pc->drawn_motor_kw = calloc(particle_count, sizeof(double));
  if (pc->drawn_electrical_kw == NULL || pc->drawn_motor_kw == NULL) {
    rc_powerchain_destroy(pc);
    return NULL;
  }
  for (size_t g = 0; g < sys->groups; g++) {
    if (is_generator(sys, g) && !alloc_generator(pc, g)) {
      rc_powerchain_destroy(pc);
      return NULL;
    }
  }
  return pc;
}

void rc_powerchain_destroy(rc_powerchain_t *pc) {
  if (pc == NULL) {
    return;
  }
  for (size_t g = 0; g < RC_MAX_GROUPS; g++) {
    free_generator(&pc->gen[g]);
  }
  free(pc->drawn_electrical_kw);
  free(pc->drawn_motor_kw);
  free(pc);
}

rc_status_t rc_powerchain_set_integrator(rc_powerchain_t *pc, rc_integrator_kind_t kind,
                                         unsigned rk4_substeps) {
  if (pc == NULL || kind > RC_INTEGRATOR_RK4 || rk4_substeps == 0) {
    return RC_E_INVALID_ARG;
  }
  pc->integrator_kind = kind;
  pc->rk4_substeps = rk4_substeps;
  return RC_OK;
}

size_t rc_powerchain_particle_count(const rc_powerchain_t *pc) {
  assert(pc != NULL);
  return pc->count;
}

const rc_system_t *rc_powerchain_system(const rc_powerchain_t *pc) {
  assert(pc != NULL);
  return &pc->sys;
}

/* Each running unit's fraction of its group's demand, r_u / sum r over the
 * running units (for motors, those not failed). It reads on[0..units-1]
 * only; callers zero the whole array anyway, as GCC cannot see that when it
 * compiles the library's fat LTO objects (CMakeLists.txt). */
static void share_fractions(const rc_system_t *sys, size_t group, const unsigned char *on,
                            double *fraction) {
  const rc_group_t *grp = &sys->group[group];
  double total_kw = 0.0;
  for (size_t k = 0; k < grp->units; k++) {
    const rc_unit_t *u = &sys->unit[grp->first_unit + k];
    total_kw += on[k] ? (is_generator(sys, group) ? u->engine.rated_power_kw
                                                  : u->motor.rated_power_kw)
                      : 0.0;
  }
  for (size_t k = 0; k < grp->units; k++) {
    const rc_unit_t *u = &sys->unit[grp->first_unit + k];
    const double r =
        is_generator(sys, group) ? u->engine.rated_power_kw : u->motor.rated_power_kw;
    fraction[k] = on[k] && total_kw > 0.0 ? r / total_kw : 0.0;
  }
}

/* Eq. 16 for every unit of generator group g: the running units share D_t
 * in proportion to their rating. The new leak areas stay in the group's
 * workspace vectors. */
static rc_status_t integrate_generators(rc_powerchain_t *pc, const rc_particles_t *in, size_t g,
                                        unsigned subset, const rc_demand_t *demand,
                                        const double *drawn_kw) {
  const rc_system_t *sys = &pc->sys;
  const rc_group_t *grp = &sys->group[g];
  generator_work_t *w = &pc->gen[g];
  const size_t n = pc->count;
  unsigned char on[RC_MAX_GROUP_UNITS] = {0};
  double fraction[RC_MAX_GROUP_UNITS];
  for (size_t k = 0; k < grp->units; k++) {
    on[k] = (subset >> k) & 1u;
  }
  share_fractions(sys, g, on, fraction);
  for (size_t k = 0; k < grp->units; k++) {
    const rc_unit_t *u = &sys->unit[grp->first_unit + k];
    const size_t off = k * n;
    const double share_kw = demand->electrical_demand_kw * fraction[k];
    memcpy(w->leak_m2 + off, in->state[u->state_dim], n * sizeof(double));
    memcpy(w->c_p + off, in->param[u->param_dim], n * sizeof(double));
    memcpy(w->c_n + off, in->param[u->param_dim + 1], n * sizeof(double));
    memset(w->running + off, on[k], n);
    for (size_t i = 0; i < n; i++) {
      w->share_kw[off + i] = drawn_kw != NULL ? drawn_kw[i] * fraction[k] : share_kw;
    }
  }
  const rc_engine_params_t *first = &pc->unit_engine[g][0];
  const double duration_s = first->operating_hours * 3600.0;
  if (pc->integrator_kind == RC_INTEGRATOR_RK4) {
    return rc_engine_integrate_rk4(pc->unit_engine[g], grp->units, w->leak_m2, w->c_p, w->c_n,
                                   w->share_kw, w->running, n, duration_s, pc->rk4_substeps);
  }
  return rc_engine_integrate(w->integrator, w->leak_m2, w->c_p, w->c_n, w->share_kw, w->running,
                             duration_s, NULL);
}

/* The leak areas integrate_generators left for group g, into `out`. */
static void put_leaks(const rc_powerchain_t *pc, size_t g, rc_particles_t *out) {
  const rc_group_t *grp = &pc->sys.group[g];
  for (size_t k = 0; k < grp->units; k++) {
    const rc_unit_t *u = &pc->sys.unit[grp->first_unit + k];
    memcpy(out->state[u->state_dim], pc->gen[g].leak_m2 + k * pc->count,
           pc->count * sizeof(double));
  }
}

/* Each running motor's share and power for one mask of motors running (bit
 * k: unit k commanded and not failed), computed on first use. */
typedef struct {
  double share[1u << RC_MAX_GROUP_UNITS][RC_MAX_GROUP_UNITS];
  double power[1u << RC_MAX_GROUP_UNITS][RC_MAX_GROUP_UNITS];
  unsigned char filled[1u << RC_MAX_GROUP_UNITS];
} share_table_t;

static void fill_shares(share_table_t *t, const rc_system_t *sys, size_t g, unsigned mask,
                        const rc_demand_t *demand) {
  const size_t units = sys->group[g].units;
  unsigned char on[RC_MAX_GROUP_UNITS] = {0};
  for (size_t k = 0; k < units; k++) {
    on[k] = (mask >> k) & 1u;
  }
  share_fractions(sys, g, on, t->share[mask]);
  for (size_t k = 0; k < units; k++) {
    t->power[mask][k] = on[k] ? demand->motor_power_kw * t->share[mask][k] : 0.0;
  }
  t->filled[mask] = 1;
}

static inline const double *shares_for(share_table_t *t, const rc_system_t *sys, size_t g,
                                       unsigned mask, const rc_demand_t *demand) {
  if (!t->filled[mask]) {
    fill_shares(t, sys, g, mask, demand);
  }
  return t->power[mask];
}

/* Eq. 17 for every motor of group g of every particle: the commanded motors
 * that have not failed share P in proportion to their rating; the others do
 * not degrade. The shares depend only on which commanded motors have not
 * failed, so they come from a table over those masks, filled on first use,
 * instead of divisions per particle. */
static void step_motors(const rc_system_t *sys, rc_particles_t *set, size_t g, unsigned subset,
                        const rc_demand_t *demand, const double *drawn_kw) {
  const rc_group_t *grp = &sys->group[g];
  const size_t units = grp->units;
  double *e[RC_MAX_GROUP_UNITS];
  const double *alpha[RC_MAX_GROUP_UNITS];
  const rc_motor_params_t *mp[RC_MAX_GROUP_UNITS];
  double fail[RC_MAX_GROUP_UNITS];
  for (size_t k = 0; k < units; k++) {
    const rc_unit_t *u = &sys->unit[grp->first_unit + k];
    e[k] = set->state[u->state_dim];
    alpha[k] = set->param[u->param_dim];
    mp[k] = &u->motor;
    /* a unit not commanded never counts as running */
    fail[k] = ((subset >> k) & 1u) ? u->motor.failure_eccentricity : -INFINITY;
  }
  share_table_t t;
  memset(t.filled, 0, (size_t)1 << units);
  if (drawn_kw != NULL) { /* uncertain demand: the table holds the shares of a 1 kW demand */
    const rc_demand_t one_kw = {.motor_power_kw = 1.0, .electrical_demand_kw = 1.0};
    for (size_t i = 0; i < set->count; i++) {
      unsigned mask = 0;
      for (size_t k = 0; k < units; k++) {
        mask |= (e[k][i] < fail[k]) ? 1u << k : 0u;
      }
      const double *per_kw = shares_for(&t, sys, g, mask, &one_kw), *share = t.share[mask];
      for (size_t k = 0; k < units; k++) {
        e[k][i] = rc_motor_next_eccentricity(mp[k], e[k][i], alpha[k][i], drawn_kw[i] * per_kw[k],
                                             share[k]);
      }
    }
    return;
  }
  if (units == 2) { /* the common case, unrolled: the same operations as the loop below */
    for (size_t i = 0; i < set->count; i++) {
      const unsigned mask = (e[0][i] < fail[0] ? 1u : 0u) | (e[1][i] < fail[1] ? 2u : 0u);
      const double *power = shares_for(&t, sys, g, mask, demand), *share = t.share[mask];
      e[0][i] = rc_motor_next_eccentricity(mp[0], e[0][i], alpha[0][i], power[0], share[0]);
      e[1][i] = rc_motor_next_eccentricity(mp[1], e[1][i], alpha[1][i], power[1], share[1]);
    }
    return;
  }
  for (size_t i = 0; i < set->count; i++) {
    unsigned mask = 0;
    for (size_t k = 0; k < units; k++) {
      mask |= (e[k][i] < fail[k]) ? 1u << k : 0u;
    }
    const double *power = shares_for(&t, sys, g, mask, demand), *share = t.share[mask];
    for (size_t k = 0; k < units; k++) {
      e[k][i] = rc_motor_next_eccentricity(mp[k], e[k][i], alpha[k][i], power[k], share[k]);
    }
  }
}

static int demand_ok(const rc_demand_t *demand) {
  return demand != NULL && isfinite(demand->electrical_demand_kw) &&
         isfinite(demand->motor_power_kw) && demand->electrical_demand_kw >= 0.0 &&
         demand->motor_power_kw >= 0.0;
}

static int subset_ok(const rc_system_t *sys, size_t g, unsigned subset) {
  return subset > 0 && subset < (1u << sys->group[g].units);
}

/* Each particle's drawn D_t and P at an uncertain `step` into the
 * workspace (returns 1), or nothing at a step whose demand is known (0). */
static int fill_drawn(rc_powerchain_t *pc, const rc_particles_t *set, const rc_mission_t *mission,
                      size_t step) {
  if (!rc_mission_step_uncertain(mission, step)) {
    return 0;
  }
  for (size_t i = 0; i < set->count; i++) {
    const rc_demand_t d = rc_demand_draw(mission, i, step);
    pc->drawn_electrical_kw[i] = d.electrical_demand_kw;
    pc->drawn_motor_kw[i] = d.motor_power_kw;
  }
  return 1;
}

/* One group's step with the step's demand, or each particle's drawn one. */
static rc_status_t step_group_with(rc_powerchain_t *pc, rc_particles_t *set, size_t group,
                                   unsigned subset, const rc_demand_t *demand, int drawn) {
  if (!is_generator(&pc->sys, group)) {
    step_motors(&pc->sys, set, group, subset, demand, drawn ? pc->drawn_motor_kw : NULL);
    return RC_OK;
  }
  rc_status_t st = integrate_generators(pc, set, group, subset, demand,
                                        drawn ? pc->drawn_electrical_kw : NULL);
  if (st == RC_OK) {
    put_leaks(pc, group, set);
  }
  return st;
}

rc_status_t rc_powerchain_step_group(rc_powerchain_t *pc, rc_particles_t *set, size_t group,
                                     unsigned subset, const rc_demand_t *demand) {
  if (pc == NULL || set == NULL || !demand_ok(demand) || group >= pc->sys.groups ||
      !subset_ok(&pc->sys, group, subset)) {
    return RC_E_INVALID_ARG;
  }
  if (set->count != pc->count || set->state_dim != pc->sys.state_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  return step_group_with(pc, set, group, subset, demand, 0);
}

static rc_status_t check_transition(const rc_powerchain_t *pc, const rc_particles_t *in,
                                    const rc_particles_t *out, size_t c) {
  if (pc == NULL || in == NULL || out == NULL || c >= pc->sys.configurations) {
    return RC_E_INVALID_ARG;
  }
  if (in->count != pc->count || out->capacity < in->count ||
      in->state_dim != pc->sys.state_dim || out->state_dim != in->state_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  return RC_OK;
}

/* The transition with the step's demand, or each particle's drawn one. */
static rc_status_t transition_with(rc_powerchain_t *pc, const rc_particles_t *in,
                                   rc_particles_t *out, size_t c, const rc_demand_t *demand,
                                   int drawn) {
  const rc_configuration_t *cfg = &pc->sys.configuration[c];
  /* Integrate into the workspaces first so a solver failure changes nothing. */
  for (size_t g = 0; g < pc->sys.groups; g++) {
    if (is_generator(&pc->sys, g)) {
      rc_status_t st = integrate_generators(pc, in, g, cfg->subset[g], demand,
                                            drawn ? pc->drawn_electrical_kw : NULL);
      if (st != RC_OK) {
        return st;
      }
    }
  }
  rc_status_t st = rc_particles_copy(out, in); /* Eq. 8: parameters and weights unchanged */
  assert(st == RC_OK);
  (void)st;
  for (size_t g = 0; g < pc->sys.groups; g++) {
    if (is_generator(&pc->sys, g)) {
      put_leaks(pc, g, out);
    } else {
      step_motors(&pc->sys, out, g, cfg->subset[g], demand, drawn ? pc->drawn_motor_kw : NULL);
    }
  }
  return RC_OK;
}

rc_status_t rc_powerchain_transition(rc_powerchain_t *pc, const rc_particles_t *in,
                                     rc_particles_t *out, size_t c, const rc_demand_t *demand) {
  if (!demand_ok(demand)) {
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = check_transition(pc, in, out, c);
  return st ? st : transition_with(pc, in, out, c, demand, 0);
}

rc_status_t rc_powerchain_transition_drawn(rc_powerchain_t *pc, const rc_particles_t *in,
                                           rc_particles_t *out, size_t c,
                                           const rc_mission_t *mission, size_t step) {
  if (mission == NULL || step >= mission->steps || !demand_ok(&mission->demand[step])) {
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = check_transition(pc, in, out, c);
  if (st != RC_OK) {
    return st;
  }
  const int drawn = fill_drawn(pc, in, mission, step);
  return transition_with(pc, in, out, c, &mission->demand[step], drawn);
}

int rc_powerchain_is_short_drawn(const rc_system_t *sys, const rc_particles_t *set, size_t i,
                                 size_t c, const rc_mission_t *mission, size_t step) {
  assert(mission != NULL && step < mission->steps && set != NULL);
  const rc_demand_t d = rc_demand_draw(mission, i, step);
  return rc_powerchain_is_short(sys, set, i, c, &d);
}

double rc_powerchain_risk_drawn(const rc_system_t *sys, const rc_particles_t *set, size_t c,
                                const rc_mission_t *mission, size_t step) {
  assert(sys != NULL && set != NULL && mission != NULL && step < mission->steps);
  if (!rc_mission_step_uncertain(mission, step)) {
    return rc_powerchain_risk(sys, set, c, &mission->demand[step]);
  }
  double short_weight = 0.0;
  double total_weight = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    total_weight += set->weight[i];
    if (rc_powerchain_is_short_drawn(sys, set, i, c, mission, step)) {
      short_weight += set->weight[i];
    }
  }
  return total_weight > 0.0 ? short_weight / total_weight : 0.0;
}

/* --- The planner's view (model.h) --- */

static const rc_system_t *sys_of(const void *self) {
  return &((const rc_powerchain_t *)self)->sys;
}

static size_t m_configurations(const void *self) { return sys_of(self)->configurations; }

static int m_fallback(const void *self, size_t step) {
  return rc_system_fallback(sys_of(self), step);
}

static size_t m_allowed(const void *self, size_t step, uint16_t *out) {
  return rc_system_allowed_list(sys_of(self), step, out);
}

static size_t m_groups(const void *self) { return sys_of(self)->groups; }

static size_t m_group_states(const void *self, size_t group, size_t *first_dim) {
  const rc_system_t *sys = sys_of(self);
  *first_dim = sys->unit[sys->group[group].first_unit].state_dim;
  return sys->group[group].units;
}

static unsigned m_group_subset(const void *self, size_t config, size_t group) {
  return sys_of(self)->configuration[config].subset[group];
}

static unsigned m_group_radix(const void *self, size_t group) {
  return 1u << sys_of(self)->group[group].units;
}

static rc_status_t m_step_group(void *self, rc_particles_t *set, size_t group, size_t config,
                                const rc_mission_t *mission, size_t step) {
  rc_powerchain_t *pc = self;
  const unsigned subset = pc->sys.configuration[config].subset[group];
  if (!rc_mission_step_uncertain(mission, step)) {
    return rc_powerchain_step_group(pc, set, group, subset, &mission->demand[step]);
  }
  if (set->count != pc->count || set->state_dim != pc->sys.state_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  const int drawn = fill_drawn(pc, set, mission, step);
  return step_group_with(pc, set, group, subset, &mission->demand[step], drawn);
}

/* Running generators hold their leak at A_L,max, so the worst reachable
 * leak is A_L,max only if no particle starts above it. */
static int m_bound_holds(const void *self, const rc_particles_t *root) {
  const rc_system_t *sys = sys_of(self);
  for (size_t u = 0; u < sys->units; u++) {
    if (!is_generator(sys, sys->unit[u].group)) {
      continue;
    }
    const double cap = sys->unit[u].engine.max_leak_area_m2;
    const double *x = root->state[sys->unit[u].state_dim];
    for (size_t i = 0; i < root->count; i++) {
      if (!(x[i] <= cap)) {
        return 0;
      }
    }
  }
  return 1;
}

static int m_group_safe(const void *self, size_t group, size_t config,
                        const rc_mission_t *mission, size_t step) {
  const rc_system_t *sys = sys_of(self);
  const size_t particles = ((const rc_powerchain_t *)self)->count;
  /* no particle's drawn demand exceeds demand_max */
  return rc_powerchain_group_always_meets(sys, group, sys->configuration[config].subset[group],
                                          rc_mission_demand_max(mission, particles, step));
}

/* The shortfall of one group for every particle, with its running units'
 * constants taken out of the particle loop; the power is summed in unit
 * order, as group_capacity_kw does. */
static void mark_group_short(const rc_system_t *sys, const rc_particles_t *set, size_t g,
                             unsigned subset, double need_kw, unsigned char *is_short) {
  const rc_group_t *grp = &sys->group[g];
  const double *x[RC_MAX_GROUP_UNITS];
  const rc_unit_t *unit[RC_MAX_GROUP_UNITS];
  size_t running = 0;
  for (size_t k = 0; k < grp->units; k++) {
    if ((subset >> k) & 1u) {
      unit[running] = &sys->unit[grp->first_unit + k];
      x[running] = set->state[unit[running]->state_dim];
      running++;
    }
  }
  if (grp->kind == RC_KIND_BOOST_LEAK) {
    for (size_t i = 0; i < set->count; i++) {
      double kw = 0.0;
      for (size_t k = 0; k < running; k++) {
        kw += rc_engine_max_power_kw(&unit[k]->engine, x[k][i]);
      }
      is_short[i] |= kw < need_kw;
    }
    return;
  }
  double rated[RC_MAX_GROUP_UNITS], fail[RC_MAX_GROUP_UNITS];
  for (size_t k = 0; k < running; k++) {
    rated[k] = unit[k]->motor.rated_power_kw;
    fail[k] = unit[k]->motor.failure_eccentricity;
  }
  if (running == 2) { /* the common case, unrolled: the same sum as the loop below */
    for (size_t i = 0; i < set->count; i++) {
      const double kw = (x[0][i] < fail[0] ? rated[0] : 0.0) + (x[1][i] < fail[1] ? rated[1] : 0.0);
      is_short[i] |= kw < need_kw;
    }
    return;
  }
  for (size_t i = 0; i < set->count; i++) {
    double kw = 0.0;
    for (size_t k = 0; k < running; k++) {
      kw += x[k][i] < fail[k] ? rated[k] : 0.0;
    }
    is_short[i] |= kw < need_kw;
  }
}

/* mark_short at an uncertain step: each particle against its own drawn
 * demand, by the same test as rc_powerchain_is_short_drawn. */
static void mark_short_drawn(const rc_system_t *sys, const rc_particles_t *set, size_t config,
                             const rc_mission_t *mission, size_t step, unsigned group_mask,
                             unsigned char *is_short) {
  for (size_t i = 0; i < set->count; i++) {
    const rc_demand_t d = rc_demand_draw(mission, i, step);
    for (size_t g = 0; g < sys->groups && !is_short[i]; g++) {
      if ((group_mask >> g) & 1u) {
        is_short[i] |= (unsigned char)rc_powerchain_group_short(
            sys, set, i, g, sys->configuration[config].subset[g], &d);
      }
    }
  }
}

static void m_mark_short(const void *self, const rc_particles_t *set, size_t config,
                         const rc_mission_t *mission, size_t step, unsigned group_mask,
                         unsigned char *is_short) {
  const rc_system_t *sys = sys_of(self);
  const rc_demand_t *demand = &mission->demand[step];
  if (rc_mission_step_uncertain(mission, step)) {
    mark_short_drawn(sys, set, config, mission, step, group_mask, is_short);
    return;
  }
  for (size_t g = 0; g < sys->groups; g++) {
    if ((group_mask >> g) & 1u) {
      mark_group_short(sys, set, g, sys->configuration[config].subset[g],
                       rc_powerchain_group_demand_kw(sys, g, demand), is_short);
    }
  }
}

static int m_point_meets(const void *self, const double *state, size_t group, size_t config,
                         const rc_mission_t *mission, size_t step) {
  const rc_system_t *sys = sys_of(self);
  return point_capacity_kw(sys, state, group, sys->configuration[config].subset[group]) >=
         rc_powerchain_group_demand_kw(sys, group, &mission->demand[step]);
}

/* Worst wear of generator group g after one step on the point estimate
 * (RK4 with 4 substeps on the leak ODE). */
static double point_generator_wear(const rc_powerchain_t *pc, const double *state,
                                   const double *param, size_t g, unsigned subset,
                                   const rc_demand_t *demand) {
  const rc_system_t *sys = &pc->sys;
  const rc_group_t *grp = &sys->group[g];
  double leak[RC_MAX_GROUP_UNITS], c_p[RC_MAX_GROUP_UNITS], c_n[RC_MAX_GROUP_UNITS];
  double share[RC_MAX_GROUP_UNITS], fraction[RC_MAX_GROUP_UNITS];
  unsigned char on[RC_MAX_GROUP_UNITS] = {0};
  for (size_t k = 0; k < grp->units; k++) {
    on[k] = (subset >> k) & 1u;
  }
  share_fractions(sys, g, on, fraction);
  for (size_t k = 0; k < grp->units; k++) {
    const rc_unit_t *u = &sys->unit[grp->first_unit + k];
    leak[k] = state[u->state_dim];
    c_p[k] = param[u->param_dim];
    c_n[k] = param[u->param_dim + 1];
    share[k] = demand->electrical_demand_kw * fraction[k];
  }
  const double duration_s = pc->unit_engine[g][0].operating_hours * 3600.0;
  rc_status_t st = rc_engine_integrate_rk4(pc->unit_engine[g], grp->units, leak, c_p, c_n, share,
                                           on, 1, duration_s, 4);
  assert(st == RC_OK);
  (void)st;
  double worst = 0.0;
  for (size_t k = 0; k < grp->units; k++) {
    const double wear = rc_powerchain_unit_wear(sys, grp->first_unit + k, leak[k]);
    worst = wear > worst ? wear : worst;
  }
  return worst;
}

/* Worst wear of motor group g after one step on the point estimate (Eq. 17). */
static double point_motor_wear(const rc_system_t *sys, const double *state, const double *param,
                               size_t g, unsigned subset, const rc_demand_t *demand) {
  const rc_group_t *grp = &sys->group[g];
  unsigned char on[RC_MAX_GROUP_UNITS] = {0};
  double fraction[RC_MAX_GROUP_UNITS];
  for (size_t k = 0; k < grp->units; k++) {
    const rc_unit_t *u = &sys->unit[grp->first_unit + k];
    on[k] = ((subset >> k) & 1u) && !rc_motor_failed(&u->motor, state[u->state_dim]);
  }
  share_fractions(sys, g, on, fraction);
  double worst = 0.0;
  for (size_t k = 0; k < grp->units; k++) {
    const rc_unit_t *u = &sys->unit[grp->first_unit + k];
    const double power_kw = on[k] ? demand->motor_power_kw * fraction[k] : 0.0;
    const double next = rc_motor_next_eccentricity(&u->motor, state[u->state_dim],
                                                   param[u->param_dim], power_kw, fraction[k]);
    const double wear = rc_powerchain_unit_wear(sys, grp->first_unit + k, next);
    worst = wear > worst ? wear : worst;
  }
  return worst;
}

static double m_point_wear(const void *self, const double *state, const double *param,
                           size_t group, size_t config, const rc_mission_t *mission,
                           size_t step) {
  const rc_powerchain_t *pc = self;
  const unsigned subset = pc->sys.configuration[config].subset[group];
  const rc_demand_t *demand = &mission->demand[step];
  return is_generator(&pc->sys, group)
             ? point_generator_wear(pc, state, param, group, subset, demand)
             : point_motor_wear(&pc->sys, state, param, group, subset, demand);
}

static double m_state_wear(const void *self, size_t dim, double value) {
  const rc_powerchain_t *pc = self;
  return rc_powerchain_unit_wear(&pc->sys, dim, value); /* one state per unit, in unit order */
}

const rc_constraints_t *rc_powerchain_constraints(const rc_powerchain_t *pc) {
  assert(pc != NULL);
  return pc->constraints.active ? &pc->constraints : NULL;
}

static const rc_constraints_t *m_constraints(const void *self) {
  return rc_powerchain_constraints(self);
}

static const rc_model_ops_t powerchain_ops = {
    .configurations = m_configurations,
    .fallback = m_fallback,
    .allowed = m_allowed,
    .groups = m_groups,
    .group_states = m_group_states,
    .group_subset = m_group_subset,
    .group_radix = m_group_radix,
    .step_group = m_step_group,
    .bound_holds = m_bound_holds,
    .group_safe = m_group_safe,
    .mark_short = m_mark_short,
    .point_meets = m_point_meets,
    .point_wear = m_point_wear,
    .state_wear = m_state_wear,
    .constraints = m_constraints,
};

rc_model_t rc_powerchain_model(rc_powerchain_t *pc) {
  assert(pc != NULL);
  return (rc_model_t){.ops = &powerchain_ops,
                      .self = pc,
                      .particles = pc->count,
                      .state_dim = pc->sys.state_dim,
                      .param_dim = pc->sys.param_dim};
}
