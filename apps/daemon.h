/* The core of reconfd: subscribes to health estimates and missions on an
 * LCM instance, plans when an estimate arrives for the known mission, and
 * publishes decisions and heartbeats. It plans for the system of its
 * scenario (any groups and units) and refuses estimates made for another
 * system. Kept apart from main() so tests can run it in-process on LCM's
 * memq:// provider. */
#ifndef RECONF_DAEMON_H
#define RECONF_DAEMON_H

#include <stddef.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "reconf/reconf.h"

typedef struct {
  const char *health_channel;
  const char *mission_channel;
  const char *decision_channel;
  const char *status_channel;
  size_t particles;     /* planning particle count; estimates are resampled to it */
  size_t max_particles; /* largest estimate accepted */
  uint64_t iterations;
  double deadline_ms;
  double memory_mib;
  uint64_t seed;
  unsigned threads;     /* root-parallel searches (reconf/parallel.h); 1 = one search */
} daemon_config_t;

/* The defaults documented in docs/deployment.md. */
void daemon_config_default(daemon_config_t *cfg);

typedef struct daemon daemon_t;

/* Reserve everything for `scenario`'s system (copied) and subscribe on
 * `lcm` (caller-owned, outlives the daemon). NULL with a reason in `why` on
 * failure. */
daemon_t *daemon_open(lcm_t *lcm, const daemon_config_t *cfg, const rc_scenario_t *scenario,
                      char *why, size_t why_size);

void daemon_close(daemon_t *d);

/* Publish the heartbeat (status message). */
void daemon_heartbeat(daemon_t *d);

typedef struct {
  uint64_t accepted;
  uint64_t rejected;
  uint64_t decisions;
  uint64_t fallbacks;
  char last_error[256];
} daemon_counts_t;

void daemon_counts(const daemon_t *d, daemon_counts_t *out);

/* Microseconds since the epoch (the time stamp of outgoing messages). */
int64_t daemon_now_us(void);

#endif
