/* Closed-loop mission simulation: each step a policy chooses a configuration
 * from the current health estimate, the configuration is applied, and the
 * estimate (and, with the particle filter, a simulated true vehicle) moves
 * on. This is reconf-sim's loop, in the library so that the simulator, the
 * Python bindings and tests run the same code. docs/monitor.md describes the
 * true vehicle and the filter, docs/planner.md the planner. */
#ifndef RECONF_SIMULATION_H
#define RECONF_SIMULATION_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/demand.h"
#include "reconf/mission.h"
#include "reconf/lowdisc.h"
#include "reconf/monitor.h"
#include "reconf/parallel.h"
#include "reconf/particles.h"
#include "reconf/planner.h"
#include "reconf/status.h"
#include "reconf/system.h"

/* The in-process policies. */
typedef enum {
  RC_SIM_STANDARD, /* the fallback: every unit when allowed (rc_system_fallback) */
  RC_SIM_GREEDY,   /* rc_greedy_choose on the estimate */
  RC_SIM_MCTSUP,   /* the planner (rc_parallel_plan) on the estimate */
  RC_SIM_POLICIES  /* count, not a policy */
} rc_sim_policy_t;

/* Where the estimate comes from. */
typedef enum {
  RC_SIM_MONITOR_PF,   /* a true vehicle drawn from the priors, read with noise, and the
                          particle filter's particles (docs/monitor.md) */
  RC_SIM_MONITOR_NONE, /* the estimate propagated under the applied configuration */
  RC_SIM_MONITORS
} rc_sim_monitor_t;

/* "standard", "greedy", "mctsup" and "pf", "none"; NULL out of range. */
const char *rc_sim_policy_name(rc_sim_policy_t policy);
const char *rc_sim_monitor_name(rc_sim_monitor_t monitor);
/* RC_E_NOT_FOUND for an unknown name (*out unchanged). */
rc_status_t rc_sim_policy_parse(const char *name, rc_sim_policy_t *out);
rc_status_t rc_sim_monitor_parse(const char *name, rc_sim_monitor_t *out);

/* The random streams of a run with seed S: the prior estimate and the
 * planner each from a generator seeded S, the true vehicle and its readings
 * from S ^ RC_SIM_TRUTH_STREAM, the filter from S ^ RC_SIM_MONITOR_STREAM,
 * the true vehicle's sea state (one uniform per run, used only when the
 * mission has sea states) from S ^ RC_SIM_SEA_STREAM.
 * Separate streams keep the estimate's draws and the planner's the same with
 * or without a monitor; the planner's is seeded like reconfd's (--seed), so
 * reconf-sim's mctsup and a reconfd with the same seed decide alike. */
#define RC_SIM_TRUTH_STREAM 0x7472756576656869ULL   /* "truevehi" */
#define RC_SIM_MONITOR_STREAM 0x6d6f6e69746f7273ULL /* "monitors" */
#define RC_SIM_SEA_STREAM 0x7365617374617465ULL     /* "seastate" */

typedef struct rc_sim rc_sim_t;

/* A simulation of `sys` (copied) with estimates of `particles` particles
 * (1..RC_MAX_PARTICLES) and `monitor`; `params` are the monitor's (NULL:
 * rc_monitor_params_default). Everything a run needs is allocated here.
 * NULL on failure, with *status (if not NULL) RC_E_INVALID_ARG for bad
 * arguments or RC_E_NO_MEMORY. */
rc_sim_t *rc_sim_create(const rc_system_t *sys, size_t particles, rc_sim_monitor_t monitor,
                        const rc_monitor_params_t *params, rc_status_t *status);

/* NULL is accepted. */
void rc_sim_destroy(rc_sim_t *sim);

/* How rc_sim_start draws the prior estimate from the next start on
 * (docs/propagation.md): RC_PARTICLE_SET_RANDOM (the default) or SOBOL. The
 * true vehicle is always one random draw. RC_E_INVALID_ARG for NULL or an
 * unknown kind. */
rc_status_t rc_sim_set_particle_set(rc_sim_t *sim, rc_particle_set_t kind);

/* Start a mission with seed `seed` (the streams above): the estimate is a
 * fresh sample of the priors (rc_lowdisc_sample_prior of the set kind
 * above, from the prior stream), or a copy of
 * `estimate` when it is not NULL (then its count must be the simulation's);
 * the true vehicle is drawn from the priors; the previous configuration is
 * the standard one; the totals are cleared. RC_E_SIZE_MISMATCH for an
 * estimate of other dimensions or count. */
rc_status_t rc_sim_start(rc_sim_t *sim, uint64_t seed, const rc_particles_t *estimate);

/* A policy's choice for one step. */
typedef struct {
  int configuration; /* index in the system's list; -1: the step allows none */
  double decision_s; /* planning time (mctsup), else 0 */
  const char *status; /* static: "planned", "deadline" (the planner answered too late:
                         the fallback), "all-units configuration not allowed", "no allowed
                         configuration" */
} rc_sim_decision_t;

/* What applying a configuration gave. */
typedef struct {
  double risk;    /* the estimate's step risk after the step (1 with no configuration) */
  int true_short; /* the true vehicle could not meet the step: 1 or 0; -1 without one */
  double speed_mps; /* the true vehicle's speed (its own draw when the mission's demand is
                       uncertain; the mean without a true vehicle) */
  double power_kw;  /* and its propulsion power */
} rc_sim_step_t;

/* What mctsup's planner is told about an uncertain demand (demand.h):
 * RC_DEMAND_MODEL_DISTRIBUTION (the default) or RC_DEMAND_MODEL_MEAN.
 * RC_E_INVALID_ARG for anything else. */
rc_status_t rc_sim_set_demand_model(rc_sim_t *sim, rc_demand_model_t model);

/* The choice of `policy` for the next step (`step`, 0-based, the simulation's
 * next) of `mission` from the current estimate. `planner` (caller-owned,
 * created for the simulation's particle count and system) is used by
 * mctsup and ignored otherwise; its answer stays in rc_sim_plan. Errors:
 * RC_E_INVALID_ARG (NULL, mctsup without a planner, an unknown policy, a
 * step outside the mission), RC_E_STATE (not started, or not the next step),
 * and the planner's or the transition's failures. */
rc_status_t rc_sim_decide(rc_sim_t *sim, rc_sim_policy_t policy, rc_parallel_t *planner,
                          const rc_mission_t *mission, size_t step, rc_sim_decision_t *out);

/* Apply `decision` (any policy's, a daemon's too) at the next step: the
 * estimate and the true vehicle move through the step; with the filter the
 * true vehicle is read and the filter updates the estimate. Adds to the
 * totals. RC_E_INVALID_ARG for a configuration outside the list, RC_E_STATE
 * as above, the transition's and the filter's errors otherwise. */
rc_status_t rc_sim_apply(rc_sim_t *sim, const rc_mission_t *mission, size_t step,
                         const rc_sim_decision_t *decision, rc_sim_step_t *out);

/* rc_sim_decide then rc_sim_apply. */
rc_status_t rc_sim_step(rc_sim_t *sim, rc_sim_policy_t policy, rc_parallel_t *planner,
                        const rc_mission_t *mission, size_t step, rc_sim_decision_t *decision,
                        rc_sim_step_t *out);

/* The current estimate, and the true vehicle (one particle; NULL with
 * monitor none). Valid until the next call on `sim`. */
const rc_particles_t *rc_sim_estimate(const rc_sim_t *sim);
const rc_particles_t *rc_sim_truth(const rc_sim_t *sim);

/* The reconfiguration constraints' history of the configurations applied
 * so far (constraints.h; it starts from the standard configuration, as
 * rc_sim_start's previous one), kept only when the system sets
 * constraints. Every policy chooses among what it admits. */
const rc_history_t *rc_sim_history(const rc_sim_t *sim);

/* The planner's last answer (mctsup). */
const rc_plan_t *rc_sim_plan(const rc_sim_t *sim);

/* What the mission came to so far. */
typedef struct {
  size_t steps;         /* steps applied */
  double summed_risk;   /* sum of the step risks */
  double last_risk;
  double decision_s;    /* summed decision times */
  size_t short_steps;   /* steps the true vehicle was short */
  size_t first_short;   /* 1-based step it first was, 0 = never */
  size_t unplannable;   /* steps with no configuration */
  int success;          /* never short (filter), or no risk at all (monitor none) */
} rc_sim_summary_t;

void rc_sim_summary(const rc_sim_t *sim, rc_sim_summary_t *out);

#endif
