/* The simulator's side of the LCM link to reconfd: publish the mission and
 * each step's health estimate, wait for the decision that answers it. */
#ifndef RECONF_DAEMON_LINK_H
#define RECONF_DAEMON_LINK_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/reconf.h"

typedef struct daemon_link daemon_link_t;

/* Open LCM at `url` and wait up to timeout_ms for the daemon's heartbeat on
 * the default status channel. NULL with a reason on failure. */
daemon_link_t *daemon_link_open(const char *url, double timeout_ms, char *why, size_t why_size);

void daemon_link_close(daemon_link_t *link);

/* Publish a mission (or an update from first_step on) and wait until the
 * daemon's status counts it as accepted. -1 with a reason on timeout or
 * rejection. */
int daemon_link_send_mission(daemon_link_t *link, const char *mission_id, const double *speed_mps,
                             size_t total_steps, size_t first_step, char *why, size_t why_size);

/* Publish the estimate for `step` and wait for its decision. Returns 0 with
 * the configuration (and the daemon's status code) or -1 on timeout, with a
 * reason. *round_trip_s is the time from publishing to the decision. */
int daemon_link_decide(daemon_link_t *link, const char *mission_id, const rc_particles_t *estimate,
                       size_t step, rc_configuration_t *cfg, int *status_code,
                       double *round_trip_s, char *why, size_t why_size);

#endif
