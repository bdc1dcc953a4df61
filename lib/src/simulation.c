/* Closed-loop mission simulation (reconf/simulation.h), reconf-sim's loop.
 *
 * 1. rc_sim_start samples the estimate (or copies the caller's) and, with the
 *    particle filter, one true vehicle, each from its own stream.
 * 2. rc_sim_decide asks a policy for the step's configuration: the fallback,
 *    the greedy choice or the planner's answer on the current estimate.
 * 3. rc_sim_apply moves the true vehicle, reads it and lets the filter update
 *    the estimate (or, with no monitor, propagates the estimate), then scores
 *    the step's risk on the new estimate and adds it to the totals.
 *
 * Uncertain demand (docs/scenario.md): the true vehicle draws its real
 * speed from the truth stream, and the filter propagates the estimate with
 * that demand, as observed (a vessel knows the speed it made and the power
 * it drew); without a monitor every particle draws its own (under the
 * mission's key). The planner gets the mission with a fresh key for its
 * particles' draws from the planner's stream at each decision, or the
 * mean mission (rc_sim_set_demand_model). The true vehicle's sea state
 * comes from one uniform of its own stream, drawn at start. Draws
 * happen only at uncertain steps, so a known mission's streams are
 * unchanged.
 *
 * Everything is allocated at create; a step allocates nothing. */
#include "reconf/simulation.h"

#include <assert.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/greedy.h"
#include "reconf/powerchain.h"

static const char *const policy_names[RC_SIM_POLICIES] = {"standard", "greedy", "mctsup"};
static const char *const monitor_names[RC_SIM_MONITORS] = {"pf", "none"};

struct rc_sim {
  rc_system_t sys;
  size_t n;
  rc_sim_monitor_t monitor;
  rc_monitor_params_t params;
  rc_powerchain_t *pc;       /* the estimate's transitions (and the filter's) */
  rc_powerchain_t *truth_pc; /* the true vehicle's, one particle */
  rc_filter_t *filter;
  void *mem;                 /* estimate, greedy's candidate set, truth */
  rc_particles_t estimate, candidate, truth;
  rc_plan_t plan;
  rc_rng_t plan_rng, truth_rng, monitor_rng;
  double sea_uniform;        /* the true vehicle's sea state (docs/demand.md) */
  int started;
  int previous;              /* the configuration of the step before */
  rc_particle_set_t particle_set; /* how the prior estimate is drawn */
  rc_history_t history;      /* the configurations applied so far, for the constraints */
  rc_demand_model_t demand_model;
  rc_sim_summary_t summary;
};

const char *rc_sim_policy_name(rc_sim_policy_t policy) {
  return (unsigned)policy < RC_SIM_POLICIES ? policy_names[policy] : NULL;
}

const char *rc_sim_monitor_name(rc_sim_monitor_t monitor) {
  return (unsigned)monitor < RC_SIM_MONITORS ? monitor_names[monitor] : NULL;
}

/* The index of `name` among `count` names, or -1. */
static int find_name(const char *const *names, int count, const char *name) {
  for (int i = 0; name != NULL && i < count; i++) {
    if (strcmp(names[i], name) == 0) {
      return i;
    }
  }
  return -1;
}

rc_status_t rc_sim_policy_parse(const char *name, rc_sim_policy_t *out) {
  const int i = find_name(policy_names, RC_SIM_POLICIES, name);
  if (i < 0 || out == NULL) {
    return RC_E_NOT_FOUND;
  }
  *out = (rc_sim_policy_t)i;
  return RC_OK;
}

rc_status_t rc_sim_monitor_parse(const char *name, rc_sim_monitor_t *out) {
  const int i = find_name(monitor_names, RC_SIM_MONITORS, name);
  if (i < 0 || out == NULL) {
    return RC_E_NOT_FOUND;
  }
  *out = (rc_sim_monitor_t)i;
  return RC_OK;
}

/* Lay the three particle sets out in one block. */
static rc_status_t carve_sets(rc_sim_t *sim) {
  const size_t set_bytes = rc_particles_bytes(&sim->sys, sim->n);
  const size_t truth_bytes = rc_particles_bytes(&sim->sys, 1);
  unsigned char *mem = malloc(2 * set_bytes + truth_bytes);
  if (mem == NULL) {
    return RC_E_NO_MEMORY;
  }
  sim->mem = mem;
  rc_status_t st = rc_particles_init(&sim->estimate, &sim->sys, sim->n, mem, set_bytes);
  st = st ? st : rc_particles_init(&sim->candidate, &sim->sys, sim->n, mem + set_bytes, set_bytes);
  return st ? st
            : rc_particles_init(&sim->truth, &sim->sys, 1, mem + 2 * set_bytes, truth_bytes);
}

rc_sim_t *rc_sim_create(const rc_system_t *sys, size_t particles, rc_sim_monitor_t monitor,
                        const rc_monitor_params_t *params, rc_status_t *status) {
  rc_status_t st = RC_E_INVALID_ARG;
  rc_sim_t *sim = NULL;
  if (sys == NULL || particles == 0 || particles > RC_MAX_PARTICLES ||
      (unsigned)monitor >= RC_SIM_MONITORS) {
    goto fail;
  }
  st = RC_E_NO_MEMORY;
  sim = calloc(1, sizeof *sim);
  if (sim == NULL) {
    goto fail;
  }
  sim->sys = *sys;
  sim->n = particles;
  sim->monitor = monitor;
  sim->particle_set = RC_DEFAULT_PARTICLE_SET;
  if (params != NULL) {
    sim->params = *params;
  } else {
    rc_monitor_params_default(&sim->params);
  }
  st = carve_sets(sim);
  if (st != RC_OK) {
    goto fail;
  }
  st = RC_E_NO_MEMORY;
  sim->pc = rc_powerchain_create(&sim->sys, particles);
  if (sim->pc == NULL) {
    goto fail;
  }
  if (monitor == RC_SIM_MONITOR_PF) {
    sim->truth_pc = rc_powerchain_create(&sim->sys, 1);
    sim->filter = rc_filter_create(&sim->params, &sim->sys, sim->pc, particles);
    if (sim->truth_pc == NULL || sim->filter == NULL) {
      goto fail;
    }
  }
  if (status != NULL) {
    *status = RC_OK;
  }
  return sim;
fail:
  rc_sim_destroy(sim);
  if (status != NULL) {
    *status = st;
  }
  return NULL;
}

void rc_sim_destroy(rc_sim_t *sim) {
  if (sim == NULL) {
    return;
  }
  rc_filter_destroy(sim->filter);
  rc_powerchain_destroy(sim->truth_pc);
  rc_powerchain_destroy(sim->pc);
  free(sim->mem);
  free(sim);
}

rc_status_t rc_sim_set_particle_set(rc_sim_t *sim, rc_particle_set_t kind) {
  if (sim == NULL || (unsigned)kind >= RC_PARTICLE_SETS) {
    return RC_E_INVALID_ARG;
  }
  sim->particle_set = kind;
  return RC_OK;
}

rc_status_t rc_sim_start(rc_sim_t *sim, uint64_t seed, const rc_particles_t *estimate) {
  if (sim == NULL) {
    return RC_E_INVALID_ARG;
  }
  rc_rng_t prior_rng;
  rc_rng_seed(&prior_rng, seed);
  rc_rng_seed(&sim->plan_rng, seed);
  rc_rng_seed(&sim->truth_rng, seed ^ RC_SIM_TRUTH_STREAM);
  rc_rng_seed(&sim->monitor_rng, seed ^ RC_SIM_MONITOR_STREAM);
  rc_rng_t sea_rng; /* its own stream: the others stay as they were */
  rc_rng_seed(&sea_rng, seed ^ RC_SIM_SEA_STREAM);
  sim->sea_uniform = rc_rng_uniform(&sea_rng);
  sim->started = 0;
  rc_status_t st;
  if (estimate != NULL) {
    st = estimate->count != sim->n ? RC_E_SIZE_MISMATCH
                                   : rc_particles_copy(&sim->estimate, estimate);
  } else {
    st = rc_lowdisc_sample_prior(&sim->estimate, sim->n, &sim->sys, sim->particle_set,
                                 &prior_rng);
  }
  if (st == RC_OK && sim->monitor == RC_SIM_MONITOR_PF) {
    st = rc_particles_sample_prior(&sim->truth, 1, &sim->sys, &sim->truth_rng);
    st = st ? st : rc_filter_start(sim->filter, &sim->estimate);
  }
  if (st != RC_OK) {
    return st;
  }
  sim->previous = rc_system_standard(&sim->sys);
  rc_history_start(&sim->history, sim->previous);
  memset(&sim->summary, 0, sizeof sim->summary);
  sim->started = 1;
  return RC_OK;
}

/* RC_OK when `step` of `mission` is the simulation's next step. */
static rc_status_t check_step(const rc_sim_t *sim, const rc_mission_t *mission, size_t step) {
  if (mission == NULL || step >= mission->steps) {
    return RC_E_INVALID_ARG;
  }
  return sim->started && step == sim->summary.steps ? RC_OK : RC_E_STATE;
}

/* The fallback for `step` where the constraints admit it, else what they
 * admit (constraints.h: staying, or the first admitted). */
static int admitted_fallback(const rc_sim_t *sim, size_t step) {
  const int c = rc_system_fallback(&sim->sys, step);
  const rc_constraints_t *cons = rc_powerchain_constraints(sim->pc);
  if (cons == NULL || c < 0) {
    return c;
  }
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t count = rc_system_allowed_list(&sim->sys, step, allowed);
  return rc_constraints_pick(cons, &sim->history, allowed, count, c);
}

rc_status_t rc_sim_set_demand_model(rc_sim_t *sim, rc_demand_model_t model) {
  if (sim == NULL || (unsigned)model >= RC_DEMAND_MODELS) {
    return RC_E_INVALID_ARG;
  }
  sim->demand_model = model;
  return RC_OK;
}

/* The planner's choice; a deadline before any answer gives the fallback. */
static rc_status_t decide_mctsup(rc_sim_t *sim, rc_parallel_t *planner,
                                 const rc_mission_t *mission, size_t step,
                                 rc_sim_decision_t *out) {
  if (planner == NULL) {
    return RC_E_INVALID_ARG;
  }
  rc_mission_t planned; /* what the planner is told of the demand */
  if (sim->demand_model == RC_DEMAND_MODEL_MEAN) {
    rc_mission_mean(&planned, mission);
    mission = &planned;
  } else if (rc_mission_uncertain(mission, step)) {
    planned = *mission;
    rc_mission_draw(&planned, rc_rng_next(&sim->plan_rng), sim->n);
    mission = &planned;
  }
  rc_status_t st = rc_powerchain_constraints(sim->pc) != NULL
                       ? rc_parallel_set_history(planner, &sim->history)
                       : RC_OK;
  st = st ? st
          : rc_parallel_plan(planner, &sim->estimate, mission, step, sim->previous,
                             &sim->plan_rng, &sim->plan);
  if (st == RC_E_DEADLINE) {
    out->configuration = admitted_fallback(sim, step);
    out->decision_s = sim->plan.stats.seconds;
    out->status = "deadline";
    return RC_OK;
  }
  if (st == RC_OK) {
    out->configuration = sim->plan.chosen;
    out->decision_s = sim->plan.stats.seconds;
  }
  return st;
}

rc_status_t rc_sim_decide(rc_sim_t *sim, rc_sim_policy_t policy, rc_parallel_t *planner,
                          const rc_mission_t *mission, size_t step, rc_sim_decision_t *out) {
  if (sim == NULL || out == NULL || (unsigned)policy >= RC_SIM_POLICIES) {
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = check_step(sim, mission, step);
  if (st != RC_OK) {
    return st;
  }
  *out = (rc_sim_decision_t){.configuration = -1, .decision_s = 0.0, .status = "planned"};
  if (policy == RC_SIM_MCTSUP) {
    st = decide_mctsup(sim, planner, mission, step, out);
    if (st != RC_OK || strcmp(out->status, "planned") != 0) {
      return st;
    }
  } else if (policy == RC_SIM_GREEDY) {
    st = rc_greedy_choose_admitted(sim->pc, &sim->estimate, &mission->demand[step], step,
                                   &sim->history, &sim->candidate, &out->configuration, NULL);
    if (st != RC_OK) {
      return st;
    }
  } else {
    out->configuration = admitted_fallback(sim, step);
    if (out->configuration >= 0 && out->configuration != rc_system_standard(&sim->sys)) {
      out->status = "all-units configuration not allowed";
    }
  }
  if (out->configuration < 0) {
    out->status = "no allowed configuration";
  }
  return RC_OK;
}

/* Move the true vehicle through the step, read it and update the estimate. */
static rc_status_t advance_filter(rc_sim_t *sim, const rc_demand_t *demand, size_t c,
                                  int *true_short) {
  rc_status_t st = rc_powerchain_transition(sim->truth_pc, &sim->truth, &sim->truth, c, demand);
  if (st != RC_OK) {
    return st;
  }
  *true_short = rc_powerchain_is_short(&sim->sys, &sim->truth, 0, c, demand);
  double reading[RC_MAX_STATE_DIM];
  rc_monitor_read(&sim->params, &sim->sys, &sim->truth, 0, &sim->truth_rng, reading);
  return rc_filter_step(sim->filter, &sim->estimate, (int)c, demand, reading, &sim->monitor_rng);
}

rc_status_t rc_sim_apply(rc_sim_t *sim, const rc_mission_t *mission, size_t step,
                         const rc_sim_decision_t *decision, rc_sim_step_t *out) {
  if (sim == NULL || decision == NULL || out == NULL) {
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = check_step(sim, mission, step);
  const int c = decision->configuration;
  if (st != RC_OK || c >= (int)sim->sys.configurations) {
    return st != RC_OK ? st : RC_E_INVALID_ARG;
  }
  const int pf = sim->monitor == RC_SIM_MONITOR_PF;
  out->speed_mps = mission->speed_mps[step];
  /* the true vehicle's real demand: its own draw at an uncertain step */
  const rc_demand_t real =
      pf ? rc_demand_sample(mission, step, rc_mission_sea_state_of(mission, sim->sea_uniform),
                            &sim->truth_rng, &out->speed_mps)
         : mission->demand[step];
  out->power_kw = real.stage[0];
  out->true_short = pf ? 1 : -1; /* with no configuration nothing runs: short */
  if (c >= 0) {
    st = pf ? advance_filter(sim, &real, (size_t)c, &out->true_short)
            : rc_powerchain_transition_drawn(sim->pc, &sim->estimate, &sim->estimate, (size_t)c,
                                             mission, step);
    if (st != RC_OK) {
      return st;
    }
  }
  /* No configuration: every particle is lost (the planner's risk 1). */
  out->risk = c < 0 ? 1.0
              : pf  ? rc_powerchain_risk(&sim->sys, &sim->estimate, (size_t)c, &real)
                    : rc_powerchain_risk_drawn(&sim->sys, &sim->estimate, (size_t)c, mission, step);
  rc_sim_summary_t *s = &sim->summary;
  s->steps++;
  if (out->true_short > 0) {
    s->first_short = s->short_steps++ ? s->first_short : s->steps;
  }
  s->unplannable += c < 0;
  s->summed_risk += out->risk;
  s->last_risk = out->risk;
  s->decision_s += decision->decision_s;
  s->success = pf ? s->short_steps == 0 : s->summed_risk == 0.0;
  sim->previous = c;
  const rc_constraints_t *cons = rc_powerchain_constraints(sim->pc);
  if (cons != NULL) {
    rc_history_push(cons, &sim->history, c);
  }
  return RC_OK;
}

rc_status_t rc_sim_step(rc_sim_t *sim, rc_sim_policy_t policy, rc_parallel_t *planner,
                        const rc_mission_t *mission, size_t step, rc_sim_decision_t *decision,
                        rc_sim_step_t *out) {
  rc_status_t st = rc_sim_decide(sim, policy, planner, mission, step, decision);
  return st ? st : rc_sim_apply(sim, mission, step, decision, out);
}

const rc_particles_t *rc_sim_estimate(const rc_sim_t *sim) {
  assert(sim != NULL);
  return &sim->estimate;
}

const rc_particles_t *rc_sim_truth(const rc_sim_t *sim) {
  assert(sim != NULL);
  return sim->monitor == RC_SIM_MONITOR_PF ? &sim->truth : NULL;
}

const rc_history_t *rc_sim_history(const rc_sim_t *sim) {
  assert(sim != NULL);
  return &sim->history;
}

const rc_plan_t *rc_sim_plan(const rc_sim_t *sim) {
  assert(sim != NULL);
  return &sim->plan;
}

void rc_sim_summary(const rc_sim_t *sim, rc_sim_summary_t *out) {
  assert(sim != NULL && out != NULL);
  *out = sim->summary;
}
