/* The power chain (powerchain.h). The groups delivering a stage carry
 * the whole quantity flowing through it (in the reference: the electrical
 * stage's D_t, the shaft stage's P). The chain knows no failure model: it
 * reaches a group's units only through their kind (kind.h).
 * 1. Demand: each stage's, from the mission (mission.h: D_0 from the step's
 *    value, D_k = D_{k-1} / efficiency_k + load_k).
 * 2. Sharing: the running units of a group that have not failed share the
 *    group's demand in proportion to their rating, the fraction r_u / sum r
 *    computed first so that equal ratings split exactly in halves, thirds,
 *    ...; for a kind whose units never fail outright the fractions are one
 *    per unit, else one per mask of units failed, from a table filled on
 *    first use.
 * 3. Transition: each group's kind steps its units over all particles at
 *    once (the boost leak's ODE by CVODE as one vector, Eq. 16; Eq. 17 in
 *    closed form). A group's states depend only on its own subsets, which is
 *    what the planner's history sharing relies on.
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

/* The demand of a stage. */
static double stage_demand(size_t stage, const rc_demand_t *demand) {
  return demand->stage[stage];
}

double rc_powerchain_group_demand(const rc_system_t *sys, size_t group,
                                     const rc_demand_t *demand) {
  assert(sys != NULL && group < sys->groups && demand != NULL);
  return stage_demand(sys->group[group].stage, demand);
}

/* Unit u's state dimensions in particle i, gathered from the set's rows. */
static void gather(const rc_system_t *sys, const double *const *state, size_t i, size_t u,
                   double *x) {
  const rc_unit_t *unit = &sys->unit[u];
  const size_t n = sys->group[unit->group].kind->states;
  for (size_t d = 0; d < n; d++) {
    x[d] = state[unit->state_dim + d][i];
  }
}

/* The power group `group` can carry with `subset` running at the states of
 * particle i of `state` (an array per state dimension), summed in unit
 * order. */
static double group_capacity_kw(const rc_system_t *sys, const double *const *state, size_t i,
                                size_t group, unsigned subset) {
  const rc_group_t *grp = &sys->group[group];
  double kw = 0.0, x[RC_KIND_MAX_STATES];
  for (size_t k = 0; k < grp->units; k++) {
    if ((subset >> k) & 1u) {
      gather(sys, state, i, grp->first_unit + k, x);
      kw += grp->kind->capacity(&sys->unit[grp->first_unit + k].model, x);
    }
  }
  return kw;
}

/* The same for a point estimate: `point` holds one value per state
 * dimension (a unit's are contiguous). */
static double point_capacity_kw(const rc_system_t *sys, const double *point, size_t group,
                                unsigned subset) {
  const rc_group_t *grp = &sys->group[group];
  double kw = 0.0;
  for (size_t k = 0; k < grp->units; k++) {
    if ((subset >> k) & 1u) {
      const rc_unit_t *u = &sys->unit[grp->first_unit + k];
      kw += grp->kind->capacity(&u->model, point + u->state_dim);
    }
  }
  return kw;
}

double rc_powerchain_group_capacity(const rc_system_t *sys, const rc_particles_t *set, size_t i,
                                       size_t group, unsigned subset) {
  assert(sys != NULL && set != NULL && i < set->count && group < sys->groups);
  return group_capacity_kw(sys, (const double *const *)set->state, i, group, subset);
}

int rc_powerchain_group_short(const rc_system_t *sys, const rc_particles_t *set, size_t i,
                              size_t group, unsigned subset, const rc_demand_t *demand) {
  assert(sys != NULL && set != NULL && demand != NULL && i < set->count && group < sys->groups);
  const double *const *state = (const double *const *)set->state;
  return group_capacity_kw(sys, state, i, group, subset) <
         rc_powerchain_group_demand(sys, group, demand);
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
  double worst_kw = 0.0;
  for (size_t k = 0; k < grp->units; k++) {
    if ((subset >> k) & 1u) {
      worst_kw += grp->kind->worst_capacity(&sys->unit[grp->first_unit + k].model);
    }
  }
  return worst_kw >= rc_powerchain_group_demand(sys, group, demand);
}

/* What group `group` with `subset` running delivers with every unit new. */
static double new_capacity_kw(const rc_system_t *sys, size_t group, unsigned subset) {
  const rc_group_t *grp = &sys->group[group];
  double kw = 0.0;
  for (size_t k = 0; k < grp->units; k++) {
    if ((subset >> k) & 1u) {
      kw += grp->kind->new_capacity(&sys->unit[grp->first_unit + k].model);
    }
  }
  return kw;
}

int rc_powerchain_step_can_be_met(const rc_system_t *sys, size_t step, const rc_demand_t *demand) {
  assert(sys != NULL && demand != NULL);
  for (size_t c = 0; c < sys->configurations; c++) {
    int met = rc_system_allowed(sys, c, step);
    for (size_t g = 0; met && g < sys->groups; g++) {
      met = new_capacity_kw(sys, g, sys->configuration[c].subset[g]) >=
            rc_powerchain_group_demand(sys, g, demand);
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

double rc_powerchain_unit_wear(const rc_system_t *sys, size_t unit, const double *x) {
  assert(sys != NULL && unit < sys->units && x != NULL);
  return rc_kind_unit_wear(rc_system_unit_kind(sys, unit), &sys->unit[unit].model, x);
}

/* --- The workspace --- */

/* One group's kind workspace and the loads and shares its step reads
 * (units * count each, unit-major: unit k's particles at [k n, (k + 1) n)). */
typedef struct {
  void *kind_work;
  double *load;
  double *fraction;
} group_work_t;

/* Each running unit's fractions for one mask of units running and not
 * failed (bit k: unit k), computed on first use. */
typedef struct {
  double fraction[1u << RC_MAX_GROUP_UNITS][RC_MAX_GROUP_UNITS];
  unsigned char filled[1u << RC_MAX_GROUP_UNITS];
} share_table_t;

/* The drawn demands of one uncertain step: every stage's for particles
 * 0..count-1, valid while `filled` and drawn under `key`. */
typedef struct {
  rc_demand_key_t key;
  int filled;
  double *kw[RC_MAX_STAGES];
} draw_slot_t;

/* How many drawn demands a workspace keeps (2 MiB): every step of a mission
 * while they fit, fewer steps for larger sets, and one step's when even
 * that is more (as many as the single row per stage kept before). */
#define DRAW_MEMO_VALUES ((size_t)1 << 18)

struct rc_powerchain {
  rc_system_t sys;
  size_t count;
  group_work_t work[RC_MAX_GROUPS];
  unsigned cheap_substeps; /* 0: each kind's exact integrator; else RK4 substeps */
  unsigned rk4_substeps;
  rc_constraints_t constraints; /* the system's reconfiguration rules */
  /* The particles' drawn demands of recent uncertain steps (draw_slot_t):
   * a step's draws are a fixed function of its key (demand.h), and drawing
   * one (a hash, a logarithm, a cosine and the chain) costs more than a
   * motor's step, so each step's are drawn once and kept under their key. */
  draw_slot_t *draw_slots;
  size_t draw_slot_count;
  double *draw_store; /* draw_slot_count * sys.stages * count values */
  uint64_t draws;     /* particle demands drawn (rc_powerchain_draws) */
  double *next_state[RC_MAX_STATE_DIM]; /* a transition's states, kept until it succeeds */
  size_t dim_unit[RC_MAX_STATE_DIM];    /* the unit of each state dimension */
  share_table_t *shares;                /* scratch for the per-mask fractions */
  /* Scratch of the shortfall and sharing loops (count entries each). The
   * model interface passes the workspace const to mark_short; these are
   * its scratch, not its state, so that path casts the const away. */
  double *capacity_kw;
  unsigned *running;
};

static void free_group(rc_powerchain_t *pc, size_t g) {
  group_work_t *w = &pc->work[g];
  if (w->kind_work != NULL) {
    pc->sys.group[g].kind->destroy(w->kind_work);
  }
  free(w->load);
  free(w->fraction);
  memset(w, 0, sizeof *w);
}

static int alloc_group(rc_powerchain_t *pc, size_t g) {
  const rc_group_t *grp = &pc->sys.group[g];
  group_work_t *w = &pc->work[g];
  const size_t len = grp->units * pc->count;
  w->load = calloc(len, sizeof(double));
  w->fraction = calloc(len, sizeof(double));
  if (grp->kind->create != NULL) {
    const rc_kind_block_t *blocks[RC_MAX_GROUP_UNITS];
    for (size_t k = 0; k < grp->units; k++) {
      blocks[k] = &pc->sys.unit[grp->first_unit + k].model;
    }
    w->kind_work = grp->kind->create(blocks, grp->units, pc->count);
    if (w->kind_work == NULL) {
      return 0;
    }
  }
  return w->load != NULL && w->fraction != NULL;
}

/* The slots of the drawn demands' memo: one per step while they fit. */
static int alloc_draws(rc_powerchain_t *pc) {
  const size_t per_step = pc->count * pc->sys.stages;
  size_t slots = DRAW_MEMO_VALUES / per_step;
  slots = slots < 1 ? 1 : slots > RC_MAX_STEPS ? RC_MAX_STEPS : slots;
  pc->draw_slots = calloc(slots, sizeof *pc->draw_slots);
  pc->draw_store = calloc(slots * per_step, sizeof(double));
  if (pc->draw_slots == NULL || pc->draw_store == NULL) {
    return 0;
  }
  pc->draw_slot_count = slots;
  for (size_t k = 0; k < slots; k++) {
    for (size_t s = 0; s < pc->sys.stages; s++) {
      pc->draw_slots[k].kw[s] = pc->draw_store + (k * pc->sys.stages + s) * pc->count;
    }
  }
  return 1;
}

static int alloc_rows(rc_powerchain_t *pc) {
  if (!alloc_draws(pc)) {
    return 0;
  }
  for (size_t d = 0; d < pc->sys.state_dim; d++) {
    pc->next_state[d] = calloc(pc->count, sizeof(double));
    if (pc->next_state[d] == NULL) {
      return 0;
    }
  }
  for (size_t u = 0; u < pc->sys.units; u++) {
    const rc_unit_t *unit = &pc->sys.unit[u];
    for (size_t d = 0; d < pc->sys.group[unit->group].kind->states; d++) {
      pc->dim_unit[unit->state_dim + d] = u;
    }
  }
  pc->shares = malloc(sizeof *pc->shares);
  pc->capacity_kw = calloc(pc->count, sizeof(double));
  pc->running = calloc(pc->count, sizeof(unsigned));
  return pc->shares != NULL && pc->capacity_kw != NULL && pc->running != NULL;
}

rc_powerchain_t *rc_powerchain_create(const rc_system_t *sys, size_t particle_count) {
  if (sys == NULL || particle_count == 0 || particle_count > RC_MAX_PARTICLES ||
      sys->groups == 0 || sys->groups > RC_MAX_GROUPS || sys->state_dim > RC_MAX_STATE_DIM) {
    return NULL;
  }
  rc_powerchain_t *pc = calloc(1, sizeof *pc);
  if (pc == NULL) {
    return NULL;
  }
  pc->sys = *sys;
  pc->count = particle_count;
  pc->cheap_substeps = 0;
  pc->rk4_substeps = 8;
  rc_constraints_from_system(&pc->constraints, sys);
  int ok = alloc_rows(pc);
  for (size_t g = 0; ok && g < sys->groups; g++) {
    ok = alloc_group(pc, g);
  }
  if (!ok) {
    rc_powerchain_destroy(pc);
    return NULL;
  }
  return pc;
}

void rc_powerchain_destroy(rc_powerchain_t *pc) {
  if (pc == NULL) {
    return;
  }
  for (size_t g = 0; g < pc->sys.groups; g++) {
    free_group(pc, g);
  }
  free(pc->draw_slots);
  free(pc->draw_store);
  for (size_t d = 0; d < RC_MAX_STATE_DIM; d++) {
    free(pc->next_state[d]);
  }
  free(pc->shares);
  free(pc->capacity_kw);
  free(pc->running);
  free(pc);
}

rc_status_t rc_powerchain_set_integrator(rc_powerchain_t *pc, rc_integrator_kind_t kind,
                                         unsigned rk4_substeps) {
  if (pc == NULL || kind > RC_INTEGRATOR_RK4 || rk4_substeps == 0) {
    return RC_E_INVALID_ARG;
  }
  pc->rk4_substeps = rk4_substeps;
  pc->cheap_substeps = kind == RC_INTEGRATOR_RK4 ? rk4_substeps : 0;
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
 * units with on[k] set. It reads on[0..units-1] only; callers zero the whole
 * array anyway, as GCC cannot see that when it compiles the library's fat
 * LTO objects (CMakeLists.txt). */
static void share_fractions(const rc_system_t *sys, size_t group, const unsigned char *on,
                            double *fraction) {
  const rc_group_t *grp = &sys->group[group];
  double total_kw = 0.0;
  for (size_t k = 0; k < grp->units; k++) {
    total_kw += on[k] ? grp->kind->rating(&sys->unit[grp->first_unit + k].model) : 0.0;
  }
  for (size_t k = 0; k < grp->units; k++) {
    const double r = grp->kind->rating(&sys->unit[grp->first_unit + k].model);
    fraction[k] = on[k] && total_kw > 0.0 ? r / total_kw : 0.0;
  }
}

/* The fractions for `mask` (bit k: unit k runs and has not failed). */
static const double *mask_fractions(share_table_t *t, const rc_system_t *sys, size_t g,
                                    unsigned mask) {
  if (!t->filled[mask]) {
    unsigned char on[RC_MAX_GROUP_UNITS] = {0};
    for (size_t k = 0; k < sys->group[g].units; k++) {
      on[k] = (mask >> k) & 1u;
    }
    share_fractions(sys, g, on, t->fraction[mask]);
    t->filled[mask] = 1;
  }
  return t->fraction[mask];
}

/* The units of group g in particle i that run under `subset` and have not
 * failed. */
static unsigned running_mask(const rc_system_t *sys, const double *const *state, size_t i,
                             size_t g, unsigned subset) {
  const rc_group_t *grp = &sys->group[g];
  unsigned mask = 0;
  double x[RC_KIND_MAX_STATES];
  for (size_t k = 0; k < grp->units; k++) {
    if ((subset >> k) & 1u) {
      gather(sys, state, i, grp->first_unit + k, x);
      mask |= grp->kind->failed(&sys->unit[grp->first_unit + k].model, x) ? 0u : 1u << k;
    }
  }
  return mask;
}

/* Every unit's load and fraction in every particle of `set` for group g
 * with `subset` commanded: the demand (the step's, or each particle's drawn
 * one) times the unit's fraction. */
static void fill_loads(rc_powerchain_t *pc, const rc_particles_t *set, size_t g, unsigned subset,
                       const rc_demand_t *demand, const double *drawn_kw) {
  const rc_system_t *sys = &pc->sys;
  const rc_group_t *grp = &sys->group[g];
  group_work_t *w = &pc->work[g];
  const size_t n = pc->count;
  const double need = stage_demand(grp->stage, demand);
  if (grp->kind->failed == NULL) { /* the commanded units share it alike in every particle */
    unsigned char on[RC_MAX_GROUP_UNITS] = {0};
    double fraction[RC_MAX_GROUP_UNITS];
    for (size_t k = 0; k < grp->units; k++) {
      on[k] = (subset >> k) & 1u;
    }
    share_fractions(sys, g, on, fraction);
    for (size_t k = 0; k < grp->units; k++) {
      const double share = need * fraction[k];
      for (size_t i = 0; i < n; i++) {
        w->fraction[k * n + i] = fraction[k];
        w->load[k * n + i] = drawn_kw != NULL ? drawn_kw[i] * fraction[k] : share;
      }
    }
    return;
  }
  share_table_t *t = pc->shares;
  memset(t->filled, 0, (size_t)1 << grp->units);
  const double *const *state = (const double *const *)set->state;
  const int rows = grp->kind->running_set != NULL;
  if (rows) { /* the masks of all particles at once */
    memset(pc->running, 0, n * sizeof *pc->running);
    for (size_t k = 0; k < grp->units; k++) {
      const rc_unit_t *u = &sys->unit[grp->first_unit + k];
      if ((subset >> k) & 1u) {
        grp->kind->running_set(&u->model, state + u->state_dim, n, (unsigned)k, pc->running);
      }
    }
  }
  for (size_t i = 0; i < n; i++) {
    const unsigned mask = rows ? pc->running[i] : running_mask(sys, state, i, g, subset);
    const double *fraction = mask_fractions(t, sys, g, mask);
    const double d = drawn_kw != NULL ? drawn_kw[i] : need;
    for (size_t k = 0; k < grp->units; k++) {
      w->fraction[k * n + i] = fraction[k];
      w->load[k * n + i] = d * fraction[k];
    }
  }
}

/* Step group g of `set` (its states read from `set`, written to the rows
 * `into`, which may be set's own) under `subset`. */
static rc_status_t step_group_into(rc_powerchain_t *pc, const rc_particles_t *set, size_t g,
                                   unsigned subset, const rc_demand_t *demand,
                                   const double *drawn_kw, double *const *into) {
  const rc_system_t *sys = &pc->sys;
  const rc_group_t *grp = &sys->group[g];
  group_work_t *w = &pc->work[g];
  const size_t n = pc->count;
  fill_loads(pc, set, g, subset, demand, drawn_kw);
  rc_kind_step_t s = {.count = n, .units = grp->units, .cheap_substeps = pc->cheap_substeps};
  const rc_kind_block_t *blocks[RC_MAX_GROUP_UNITS];
  for (size_t k = 0; k < grp->units; k++) {
    const rc_unit_t *u = &sys->unit[grp->first_unit + k];
    blocks[k] = &u->model;
    for (size_t d = 0; d < grp->kind->states; d++) {
      if (into[u->state_dim + d] != set->state[u->state_dim + d]) {
        memcpy(into[u->state_dim + d], set->state[u->state_dim + d], n * sizeof(double));
      }
      s.state[k][d] = into[u->state_dim + d];
    }
    for (size_t d = 0; d < grp->kind->params; d++) {
      s.param[k][d] = set->param[u->param_dim + d];
    }
    s.load[k] = w->load + k * n;
    s.fraction[k] = w->fraction + k * n;
    s.running[k] = (subset >> k) & 1u;
  }
  return grp->kind->step(w->kind_work, blocks, &s);
}

static int demand_ok(const rc_system_t *sys, const rc_demand_t *demand) {
  for (size_t k = 0; demand != NULL && k < sys->stages; k++) {
    if (!(isfinite(demand->stage[k]) && demand->stage[k] >= 0.0)) {
      return 0;
    }
  }
  return demand != NULL;
}

static int subset_ok(const rc_system_t *sys, size_t g, unsigned subset) {
  return subset > 0 && subset < (1u << sys->group[g].units);
}

/* Each particle's drawn demand per stage at an uncertain `step` (the
 * workspace's count particles), or NULL at a step whose demand is known.
 * The memo's slot for the step is drawn again only when its key differs:
 * the same values as drawing them now, bit for bit. */
static const draw_slot_t *fill_drawn(rc_powerchain_t *pc, const rc_mission_t *mission,
                                     size_t step) {
  if (!rc_mission_step_uncertain(mission, step)) {
    return NULL;
  }
  rc_demand_key_t key;
  rc_demand_step_key(mission, step, &key);
  draw_slot_t *slot = &pc->draw_slots[step % pc->draw_slot_count];
  if (slot->filled && rc_demand_key_equal(&slot->key, &key)) {
    return slot;
  }
  for (size_t i = 0; i < pc->count; i++) {
    const rc_demand_t d = rc_demand_draw(mission, i, step);
    for (size_t s = 0; s < pc->sys.stages; s++) {
      slot->kw[s][i] = stage_demand(s, &d);
    }
  }
  pc->draws += pc->count;
  slot->key = key;
  slot->filled = 1;
  return slot;
}

/* The drawn demands of group g's stage in `drawn`, or NULL with none. */
static const double *drawn_of(const rc_powerchain_t *pc, const draw_slot_t *drawn, size_t g) {
  return drawn != NULL ? drawn->kw[pc->sys.group[g].stage] : NULL;
}

uint64_t rc_powerchain_draws(const rc_powerchain_t *pc) {
  assert(pc != NULL);
  return pc->draws;
}

/* One group's step in place with the step's demand, or each particle's
 * drawn one. */
static rc_status_t step_group_with(rc_powerchain_t *pc, rc_particles_t *set, size_t group,
                                   unsigned subset, const rc_demand_t *demand,
                                   const draw_slot_t *drawn) {
  return step_group_into(pc, set, group, subset, demand, drawn_of(pc, drawn, group), set->state);
}

rc_status_t rc_powerchain_step_group(rc_powerchain_t *pc, rc_particles_t *set, size_t group,
                                     unsigned subset, const rc_demand_t *demand) {
  if (pc == NULL || set == NULL || !demand_ok(&pc->sys, demand) || group >= pc->sys.groups ||
      !subset_ok(&pc->sys, group, subset)) {
    return RC_E_INVALID_ARG;
  }
  if (set->count != pc->count || set->state_dim != pc->sys.state_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  return step_group_with(pc, set, group, subset, demand, NULL);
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

/* The transition with the step's demand, or each particle's drawn one:
 * every group steps into the workspace's rows first, so that a solver
 * failure changes nothing. */
static rc_status_t transition_with(rc_powerchain_t *pc, const rc_particles_t *in,
                                   rc_particles_t *out, size_t c, const rc_demand_t *demand,
                                   const draw_slot_t *drawn) {
  const rc_configuration_t *cfg = &pc->sys.configuration[c];
  for (size_t g = 0; g < pc->sys.groups; g++) {
    rc_status_t st = step_group_into(pc, in, g, cfg->subset[g], demand, drawn_of(pc, drawn, g),
                                     pc->next_state);
    if (st != RC_OK) {
      return st;
    }
  }
  rc_status_t st = rc_particles_copy(out, in); /* Eq. 8: parameters and weights unchanged */
  assert(st == RC_OK);
  (void)st;
  for (size_t d = 0; d < pc->sys.state_dim; d++) {
    memcpy(out->state[d], pc->next_state[d], pc->count * sizeof(double));
  }
  return RC_OK;
}

rc_status_t rc_powerchain_transition(rc_powerchain_t *pc, const rc_particles_t *in,
                                     rc_particles_t *out, size_t c, const rc_demand_t *demand) {
  if (pc == NULL || !demand_ok(&pc->sys, demand)) {
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = check_transition(pc, in, out, c);
  return st ? st : transition_with(pc, in, out, c, demand, NULL);
}

rc_status_t rc_powerchain_transition_drawn(rc_powerchain_t *pc, const rc_particles_t *in,
                                           rc_particles_t *out, size_t c,
                                           const rc_mission_t *mission, size_t step) {
  if (pc == NULL || mission == NULL || step >= mission->steps ||
      !demand_ok(&pc->sys, &mission->demand[step])) {
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = check_transition(pc, in, out, c);
  if (st != RC_OK) {
    return st;
  }
  return transition_with(pc, in, out, c, &mission->demand[step], fill_drawn(pc, mission, step));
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
  return sys->group[group].units * sys->group[group].kind->states;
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
  return step_group_with(pc, set, group, subset, &mission->demand[step],
                         fill_drawn(pc, mission, step));
}

/* The kinds' worst capacities hold only where they were derived (a
 * boost leak's A <= A_L,max): every particle of the root must lie there. */
static int m_bound_holds(const void *self, const rc_particles_t *root) {
  const rc_system_t *sys = sys_of(self);
  double x[RC_KIND_MAX_STATES];
  for (size_t u = 0; u < sys->units; u++) {
    const rc_kind_t *kind = rc_system_unit_kind(sys, u);
    for (size_t i = 0; kind->bounded != NULL && i < root->count; i++) {
      gather(sys, (const double *const *)root->state, i, u, x);
      if (!kind->bounded(&sys->unit[u].model, x)) {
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

/* The shortfall of one group for every particle: the capacities of its
 * running units summed in unit order, as group_capacity_kw does, against
 * need_kw, or each particle's own need_each[i] when it is not NULL. */
static void mark_group_short(rc_powerchain_t *pc, const rc_particles_t *set, size_t g,
                             unsigned subset, double need_kw, const double *need_each,
                             unsigned char *is_short) {
  const rc_system_t *sys = &pc->sys;
  const rc_group_t *grp = &sys->group[g];
  const double *const *state = (const double *const *)set->state;
  if (grp->kind->capacity_add == NULL || set->count > pc->count) {
    for (size_t i = 0; i < set->count; i++) {
      is_short[i] |= group_capacity_kw(sys, state, i, g, subset) <
                     (need_each != NULL ? need_each[i] : need_kw);
    }
    return;
  }
  double *kw = pc->capacity_kw; /* the same sums, unit by unit over all particles */
  memset(kw, 0, set->count * sizeof *kw);
  for (size_t k = 0; k < grp->units; k++) {
    if ((subset >> k) & 1u) {
      const rc_unit_t *u = &sys->unit[grp->first_unit + k];
      grp->kind->capacity_add(&u->model, state + u->state_dim, set->count, kw);
    }
  }
  for (size_t i = 0; i < set->count; i++) {
    is_short[i] |= kw[i] < (need_each != NULL ? need_each[i] : need_kw);
  }
}

/* mark_short for a set larger than the workspace at an uncertain step: each
 * particle's demand drawn here, by the same test as
 * rc_powerchain_is_short_drawn. */
static void mark_short_each_drawn(const rc_system_t *sys, const rc_particles_t *set,
                                  size_t config, const rc_mission_t *mission, size_t step,
                                  unsigned group_mask, unsigned char *is_short) {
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

/* Each group of the mask against the step's demand, or at an uncertain step
 * each particle against its own drawn demand (kept under the step's key). */
static void m_mark_short(const void *self, const rc_particles_t *set, size_t config,
                         const rc_mission_t *mission, size_t step, unsigned group_mask,
                         unsigned char *is_short) {
  const rc_system_t *sys = sys_of(self);
  const rc_demand_t *demand = &mission->demand[step];
  /* The memo of the draws is scratch too (its values are a function of
   * their key), so this path casts the const away as mark_group_short's. */
  rc_powerchain_t *pc = (rc_powerchain_t *)self;
  if (rc_mission_step_uncertain(mission, step) && set->count > pc->count) {
    mark_short_each_drawn(sys, set, config, mission, step, group_mask, is_short);
    return;
  }
  const draw_slot_t *drawn = fill_drawn(pc, mission, step); /* NULL: the demand is known */
  for (size_t g = 0; g < sys->groups; g++) {
    if ((group_mask >> g) & 1u) {
      const double need_kw = drawn != NULL ? 0.0 : rc_powerchain_group_demand(sys, g, demand);
      mark_group_short(pc, set, g, sys->configuration[config].subset[g], need_kw,
                       drawn_of(pc, drawn, g), is_short);
    }
  }
}

static int m_point_meets(const void *self, const double *state, size_t group, size_t config,
                         const rc_mission_t *mission, size_t step) {
  const rc_system_t *sys = sys_of(self);
  return point_capacity_kw(sys, state, group, sys->configuration[config].subset[group]) >=
         rc_powerchain_group_demand(sys, group, &mission->demand[step]);
}

/* Worst wear of group g's units after one step on the point estimate
 * (`state` and `param` per dimension): the running units that have not
 * failed share the demand, and each unit's kind steps it alone. */
static double m_point_wear(const void *self, const double *state, const double *param,
                           size_t group, size_t config, const rc_mission_t *mission,
                           size_t step) {
  const rc_powerchain_t *pc = self;
  const rc_system_t *sys = &pc->sys;
  const rc_group_t *grp = &sys->group[group];
  const unsigned subset = sys->configuration[config].subset[group];
  const double need = stage_demand(grp->stage, &mission->demand[step]);
  unsigned char on[RC_MAX_GROUP_UNITS] = {0};
  double fraction[RC_MAX_GROUP_UNITS];
  for (size_t k = 0; k < grp->units; k++) {
    const rc_unit_t *u = &sys->unit[grp->first_unit + k];
    on[k] = ((subset >> k) & 1u) &&
            !(grp->kind->failed != NULL && grp->kind->failed(&u->model, state + u->state_dim));
  }
  share_fractions(sys, group, on, fraction);
  double worst = 0.0;
  for (size_t k = 0; k < grp->units; k++) {
    const rc_unit_t *u = &sys->unit[grp->first_unit + k];
    double x[RC_KIND_MAX_STATES];
    memcpy(x, state + u->state_dim, grp->kind->states * sizeof(double));
    grp->kind->point_step(&u->model, x, param + u->param_dim, on[k] ? need * fraction[k] : 0.0,
                          fraction[k], on[k]);
    const double wear = rc_kind_unit_wear(grp->kind, &u->model, x);
    worst = wear > worst ? wear : worst;
  }
  return worst;
}

static double m_state_wear(const void *self, size_t dim, double value) {
  const rc_powerchain_t *pc = self;
  const size_t u = pc->dim_unit[dim];
  return rc_kind_state_wear(rc_system_unit_kind(&pc->sys, u), &pc->sys.unit[u].model,
                            dim - pc->sys.unit[u].state_dim, value);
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
