/* Health monitor: noisy readings of a (simulated) true vehicle, and the
 * particle filter over states and parameters whose particles are the health
 * estimate. Both work on any system (system.h): one reading per state
 * dimension, read as its kind's table says (kind.h: Gaussian, log-normal or
 * not at all) with the noise the unit's own key gives. docs/monitor.md
 * describes the noise model and the filter. */
#ifndef RECONF_MONITOR_H
#define RECONF_MONITOR_H

#include <stddef.h>

#include "reconf/mission.h"
#include "reconf/particles.h"
#include "reconf/powerchain.h"
#include "reconf/rng.h"
#include "reconf/status.h"
#include "reconf/system.h"

typedef struct {
  double move_scale;  /* random-walk proposal sd, in posterior standard deviations */
  unsigned moves;     /* Metropolis-Hastings moves per resampling */
} rc_monitor_params_t;

/* The documented defaults. */
void rc_monitor_params_default(rc_monitor_params_t *params);

/* One reading of every state of particle `i` of `truth` (a set of `sys`'s
 * dimensions), by state dimension into `reading`, in dimension order, one
 * random draw each for a dimension that is read (normal: x + N(0, s^2);
 * log-normal: max(x, 1e-300) exp(N(0, s^2)); s the unit's noise key, e.g.
 * reading_sd_m2 of a boost_leak unit, reading_log_sd of an eccentricity
 * one) and NAN without a draw for one that is not. Entries past
 * sys->state_dim are left alone. */
void rc_monitor_read(const rc_monitor_params_t *params, const rc_system_t *sys,
                     const rc_particles_t *truth, size_t i, rc_rng_t *rng,
                     double reading[RC_MAX_STATE_DIM]);

/* How every state dimension of a system is read: its kind (normal,
 * log-normal or none) and noise s, by dimension. What the filter weighs
 * readings with, and what a planner that weighs simulated readings (a
 * continuous-observation POMDP solver, docs/benchmark.md) needs. */
typedef struct {
  size_t dims;
  rc_reading_t kind[RC_MAX_STATE_DIM];
  double noise[RC_MAX_STATE_DIM];
} rc_reading_model_t;

/* The reading model of `sys` (its units' kinds and noise keys). */
void rc_monitor_reading_model(const rc_system_t *sys, rc_reading_model_t *model);

/* Non-zero when `reading` (model->dims values) is one the model can give: a
 * finite value for every dimension that is read, a positive one where it is
 * log-normal (a dimension not read may hold anything, NAN by
 * rc_monitor_read). */
int rc_monitor_reading_ok(const rc_reading_model_t *model, const double *reading);

/* The log-likelihood of `reading` for particle `i` of `set`, up to a
 * constant that depends on the model alone: minus half the sum of z^2 over
 * the dimensions that are read, z = (r - x) / s for a normal reading and
 * (ln r - ln max(x, 1e-300)) / s for a log-normal one (docs/monitor.md).
 * The reading must pass rc_monitor_reading_ok. */
double rc_monitor_reading_loglik(const rc_reading_model_t *model, const rc_particles_t *set,
                                 size_t i, const double *reading);

/* The filter: every particle is a hypothesis of the system's parameters
 * whose states follow deterministically from the initial states and the
 * applied configurations (the models have no process noise), weighted by
 * the likelihood of all readings so far. Every step it resamples and moves
 * every particle's parameters by Metropolis-Hastings against the full
 * posterior (the units' priors times the likelihood of every reading),
 * re-simulating the states from the start for each proposal, so the
 * parameter particles do not collapse and the estimate handed on is equally
 * weighted. Opaque; all memory at create, none in a step. */
typedef struct rc_filter rc_filter_t;

/* A filter for sets of exactly `particles` particles of `sys` (its priors
 * and reading noise are copied); `pc` must be a transition workspace for
 * that count and a system of the same layout (caller-owned, outlives the
 * filter). NULL for bad arguments or on allocation failure. */
rc_filter_t *rc_filter_create(const rc_monitor_params_t *params, const rc_system_t *sys,
                              rc_powerchain_t *pc, size_t particles);

void rc_filter_destroy(rc_filter_t *filter);

/* Start from `set` (the prior particles at step 0, kept as the start of
 * every re-simulation). */
rc_status_t rc_filter_start(rc_filter_t *filter, const rc_particles_t *set);

/* One mission step: propagate `set` under configuration `config` (an index
 * into the system's list) and `demand`, and update it with `reading` (one
 * value per state dimension) taken at the end of the step. `set` is the
 * estimate for the next step afterwards. RC_E_INVALID_ARG for a bad
 * configuration or reading (not finite; an eccentricity not above 0; set
 * unchanged), RC_E_CAPACITY past RC_MAX_STEPS steps, RC_E_SOLVER from the
 * transition. */
rc_status_t rc_filter_step(rc_filter_t *filter, rc_particles_t *set, int config,
                           const rc_demand_t *demand, const double reading[RC_MAX_STATE_DIM],
                           rc_rng_t *rng);

/* Times the filter resampled and moved, and moves accepted, so far. */
void rc_filter_counts(const rc_filter_t *filter, size_t *resamplings, size_t *accepted,
                      size_t *proposed);

#endif
