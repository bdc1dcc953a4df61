/* The mission: required speed per step and what each step asks of the
 * power chain (section 4.1; the reference scenario's speed list). */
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

/* What one mission step asks of the system. */
typedef struct {
  double motor_power_kw;       /* P from Eq. 15: the motor groups must deliver this */
  double electrical_demand_kw; /* D_t = P / eta + hotel: the generator groups supply this */
} rc_demand_t;

/* Uncertain demand (docs/scenario.md, "Uncertain demand"): a step's speed
 * may be normal with mean speed_mps[t] and standard deviation
 * speed_sd_mps[t]; draws are truncated at RC_DEMAND_Z_MAX standard
 * deviations and clamped to [0, RC_MAX_SPEED_MPS]. */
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
  double power_per_speed3_kw; /* P = k U^3 (Eqs. 11-15 give P exactly cubic in U) */
  double efficiency;          /* the electrical chain's eta and hotel load, for D_t */
  double hotel_load_kw;
} rc_mission_t;

/* Build a mission of `steps` (1..RC_MAX_STEPS) steps from the required
 * speeds (finite, >= 0), converting each to power with the vessel model and
 * to D_t with the system's electrical chain. RC_E_INVALID_ARG for bad
 * arguments, RC_E_CAPACITY for too many steps. On failure *mission is
 * unchanged. */
rc_status_t rc_mission_build(rc_mission_t *mission, const rc_vessel_params_t *vessel,
                             const rc_system_t *sys, const double *speed_mps, size_t steps);

/* Give the first `steps` steps (<= mission->steps) the speed standard
 * deviations sd_mps[] (finite, 0..RC_MAX_SPEED_MPS); later steps keep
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

/* The demand at speed `speed_mps` (>= 0) on the mission's cubic power law. */
rc_demand_t rc_mission_demand_at(const rc_mission_t *mission, double speed_mps);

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
