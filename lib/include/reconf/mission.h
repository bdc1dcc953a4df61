/* The mission: what each step asks of the chain. Two forms (docs/demand.md,
 * "Missions"): a vessel's required speed per step, turned into shaft power
 * by the vessel model (section 4.1; the reference scenario's speed list),
 * or the demand of the chain's stage 0 per step, given directly in that
 * stage's unit (a pumping station's flow, a rover's shaft power). Either
 * way a step is one number, its *value* x_t (a speed in m/s, or a demand),
 * and stage 0's demand is k x^p + load_0 (speeds: k = P at 1 m/s, p = 3;
 * demands: k = 1, p = 1); every later stage's follows the chain. The
 * arrays keep the names of the speed form (speed_mps, speed_sd_mps): in a
 * demand mission they hold demands, in stage 0's unit. */
#ifndef RECONF_MISSION_H
#define RECONF_MISSION_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/status.h"
#include "reconf/system.h"
#include "reconf/vessel.h"

/* The fastest speed a mission step may ask for, m/s (about 97 knots: far
 * beyond any surface vessel; faster is an input error, not a plan). */
#define RC_MAX_SPEED_MPS 50.0

/* The largest demand a step of a demand mission may ask for (in stage 0's
 * unit; larger is an input error). */
#define RC_MAX_DEMAND 1e9

/* What one mission step asks of the system: the demand of every stage of
 * the chain (system.h), stage 0 first. In the reference stage[0] is the
 * shaft power P (Eq. 15) the motors deliver and stage[1] the electrical
 * demand D_t = P / eta + hotel the generators supply. */
typedef struct {
  double stage[RC_MAX_STAGES];
} rc_demand_t;

/* The two forms of a mission. */
typedef enum {
  RC_MISSION_SPEEDS,  /* values are speeds, m/s, through the vessel model */
  RC_MISSION_DEMANDS, /* values are stage 0's demand, in its unit */
} rc_mission_form_t;

/* Uncertain demand (docs/scenario.md, "Uncertain demand"): a step's value
 * may be normal with mean speed_mps[t] and standard deviation
 * speed_sd_mps[t]; draws are truncated at RC_DEMAND_Z_MAX standard
 * deviations and clamped to [0, value_max]. */
#define RC_DEMAND_Z_MAX 4.0

/* Sea states (docs/demand.md, "Sea states"): a mission may carry up to
 * RC_MAX_SEA_STATES weighted states, each a speed factor f_k in
 * (0, RC_SEA_FACTOR_MAX] and a weight w_k in (0, RC_SEA_WEIGHT_MAX]; a
 * particle draws one state for the whole mission with probability
 * w_k / sum w, and its speed at every step is f_k times the step's (drawn)
 * speed. */
#define RC_MAX_SEA_STATES 8
#define RC_SEA_FACTOR_MAX 3.0
#define RC_SEA_WEIGHT_MAX 1e6

typedef struct {
  size_t steps;
  double speed_mps[RC_MAX_STEPS];  /* the mean speed of each step */
  rc_demand_t demand[RC_MAX_STEPS]; /* at the mean speed */
  double speed_sd_mps[RC_MAX_STEPS]; /* 0: the speed is known (the default) */
  rc_demand_t demand_bound[RC_MAX_STEPS]; /* at the fastest speed any draw can give */
  /* The key of the particles' draws (demand.h): particle i's demand at step
   * t is a fixed function of (demand_seed, i, t). A planner's caller sets it
   * once per plan with rc_mission_draw, which also records in demand_max the
   * largest demand particles [0, drawn_particles) draw (the exact bound
   * behind the planner's safe-group shortcut); with drawn_particles 0,
   * demand_max is demand_bound. */
  uint64_t demand_seed;
  size_t drawn_particles;
  rc_demand_t demand_max[RC_MAX_STEPS];
  /* Sea states: 0 (none, the default) to RC_MAX_SEA_STATES; sea_cdf[k] is
   * the probability of states 0..k (the last exactly 1). */
  size_t sea_states;
  double sea_weight[RC_MAX_SEA_STATES];
  double sea_factor[RC_MAX_SEA_STATES];
  double sea_cdf[RC_MAX_SEA_STATES];
  rc_mission_form_t form;
  /* Stage 0's demand (before its own load) is value_coeff x^3 for speeds
   * (k U^3: Eqs. 11-15 give P exactly cubic in U), value_coeff x (k = 1)
   * for demands. */
  double value_coeff;
  double value_max; /* RC_MAX_SPEED_MPS or RC_MAX_DEMAND: draws are clamped here */
  /* The chain, for every stage's demand (copied from the system). */
  size_t stages;
  double stage_efficiency[RC_MAX_STAGES];
  double stage_load[RC_MAX_STAGES];
} rc_mission_t;

/* Build a mission of `steps` (1..RC_MAX_STEPS) steps from the required
 * speeds (finite, >= 0), converting each to power with the vessel model and
 * to D_t with the system's electrical chain. RC_E_INVALID_ARG for bad
 * arguments, RC_E_CAPACITY for too many steps. On failure *mission is
 * unchanged. */
rc_status_t rc_mission_build(rc_mission_t *mission, const rc_vessel_params_t *vessel,
                             const rc_system_t *sys, const double *speed_mps, size_t steps);

/* Build a demand mission of `steps` steps: stage 0's demand per step
 * (finite, 0 .. RC_MAX_DEMAND, in its unit), every later stage's from the
 * chain. Errors as rc_mission_build. */
rc_status_t rc_mission_build_demands(rc_mission_t *mission, const rc_system_t *sys,
                                     const double *demand, size_t steps);

/* rc_mission_build or rc_mission_build_demands, as `form` says (`vessel`
 * is not used for demands and may then be NULL): a mission rebuilt from
 * new values keeps its form. */
rc_status_t rc_mission_build_form(rc_mission_t *mission, rc_mission_form_t form,
                                  const rc_vessel_params_t *vessel, const rc_system_t *sys,
                                  const double *values, size_t steps);

/* Give the first `steps` steps (<= mission->steps) the value standard
 * deviations sd_mps[] (finite, 0..value_max); later steps keep
 * theirs. RC_E_INVALID_ARG for bad arguments, the mission unchanged. */
rc_status_t rc_mission_set_speed_sd(rc_mission_t *mission, const double *sd_mps, size_t steps);

/* Give the mission `count` (0..RC_MAX_SEA_STATES; 0 removes them) sea
 * states: weights[k] (finite, in (0, RC_SEA_WEIGHT_MAX]) and speed factors
 * factors[k] (in (0, RC_SEA_FACTOR_MAX]); both may be NULL when count is 0.
 * RC_E_INVALID_ARG for bad arguments, the mission unchanged. */
rc_status_t rc_mission_set_sea_states(rc_mission_t *mission, const double *weights,
                                      const double *factors, size_t count);

/* Non-zero when `step`'s demand is uncertain: its speed has a standard
 * deviation or the mission has sea states. Where it is 0 the known-demand
 * code runs, unchanged. */
int rc_mission_step_uncertain(const rc_mission_t *mission, size_t step);

/* Non-zero when some step from `step` on is uncertain. */
int rc_mission_uncertain(const rc_mission_t *mission, size_t step);

/* The sea state whose probability interval holds `u` in [0, 1): the first k
 * with u < sea_cdf[k]. 0 when the mission has none. */
size_t rc_mission_sea_state_of(const rc_mission_t *mission, double u);

/* The probability-weighted mean of the sea states' factors (1 when none). */
double rc_mission_mean_sea_factor(const rc_mission_t *mission);

/* The demand of every stage at value x (>= 0: a speed, or stage 0's
 * demand), on the mission's law k x^p and its chain. */
rc_demand_t rc_mission_demand_at(const rc_mission_t *mission, double value);

/* The demand of every stage when stage 0's is `last` (the chain alone):
 * D_0 = last + load_0, D_k = D_{k-1} / efficiency_k + load_k. */
rc_demand_t rc_chain_demand(const rc_system_t *sys, double last);

/* Key the mission's draws with `seed` for sets of up to `particles`
 * particles: demand_max[t] becomes the largest demand those particles draw
 * at step t (demand_bound for a set of more). No effect on steps whose
 * speed is known. */
void rc_mission_draw(rc_mission_t *mission, uint64_t seed, size_t particles);

/* The demand no particle of a set of `particles` draws above at `step`:
 * demand_max when the mission's draws were keyed for that many, else
 * demand_bound. */
const rc_demand_t *rc_mission_demand_max(const rc_mission_t *mission, size_t particles,
                                         size_t step);

/* The same mission with every standard deviation 0 and, with sea states,
 * every step's speed (and demand) times their weighted mean factor and no
 * sea states: what a planner that assumes the mean sees. */
void rc_mission_mean(rc_mission_t *out, const rc_mission_t *mission);

#endif
