/* The simulator's side of the LCM link to reconfd: publish the mission and
 * each step's health estimate (a particle set of the system's dimensions,
 * with the system's fingerprint), wait for the decision that answers it and
 * read its configuration back by index, checked against the system. */
#ifndef RECONF_DAEMON_LINK_H
#define RECONF_DAEMON_LINK_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/reconf.h"

typedef struct daemon_link daemon_link_t;

/* Every wait below ends with a timeout once timeout_ms have passed since
 * the later of its start and the last status saying reconfd is busy
 * (planning, or an estimate queued): as long as the daemon's heartbeat says
 * it is at work, the link waits for its answer, so a slow machine's long
 * decision is not taken for a lost one. No wait lasts longer than 30
 * minutes (or timeout_ms, if longer), a safety net. */

/* Open LCM at `url` for the system `sys` (copied) and wait up to timeout_ms
 * for the daemon's heartbeat on the default status channel. NULL with a
 * reason on failure. */
daemon_link_t *daemon_link_open(const char *url, const rc_system_t *sys, double timeout_ms,
                                char *why, size_t why_size);

void daemon_link_close(daemon_link_t *link);

/* Publish a mission (or an update from first_step on) and wait until the
 * daemon's status counts it as accepted. -1 with a reason on timeout or
 * rejection. */
int daemon_link_send_mission(daemon_link_t *link, const char *mission_id, const double *speed_mps,
                             size_t total_steps, size_t first_step, char *why, size_t why_size);

/* The speed standard deviations of the missions sent from now on (uncertain
 * demand, docs/demand.md; all 0 at open): `steps` values from step 0. */
void daemon_link_set_speed_sd(daemon_link_t *link, const double *sd_mps, size_t steps);

/* The mission's sea states (0..RC_MAX_SEA_STATES), sent with every mission
 * message from now on (each message carries the whole set). */
void daemon_link_set_sea_states(daemon_link_t *link, const double *weights, const double *factors,
                                size_t count);

/* Publish the estimate for `step` (laid out for the link's system) and wait
 * for its decision. Returns 0 with the configuration (index into the
 * system's list; -1 only when the step allows none) and the daemon's status
 * code, or -1 with a reason: a timeout, an estimate of other dimensions, or
 * a decision that is not for this system (fingerprint), names a
 * configuration not allowed at the step, or whose name or unit_on disagree
 * with its index (rc_message_decision_read). *round_trip_s is the time from
 * publishing to the decision. */
int daemon_link_decide(daemon_link_t *link, const char *mission_id, const rc_particles_t *estimate,
                       size_t step, int *configuration, int *status_code, double *round_trip_s,
                       char *why, size_t why_size);

/* After daemon_link_decide: wait (up to the timeout) for the advice the
 * daemon publishes for that decision (docs/advice.md), or for a status
 * saying it is idle without one. 1 with *out (the advised speeds of the
 * whole mission, checked against the system and the mission as sent; the
 * plan's configurations), 0 when none came, -1 with a reason on timeout. */
int daemon_link_advice(daemon_link_t *link, rc_advice_t *out, char *why, size_t why_size);

#endif
