/* The core of reconfd: subscribes to health estimates and missions on an
 * LCM instance, plans when an estimate arrives for the known mission, and
 * publishes decisions and heartbeats. It plans for the system of its
 * scenario (any groups and units) and refuses estimates made for another
 * system. Kept apart from main() so tests can run it in-process on LCM's
 * memq:// provider.
 *
 * Two ways to run it:
 * - inline (cfg.background 0, the unit tests): the estimate handler plans
 *   and answers at once, in the thread that calls lcm_handle; the caller
 *   publishes heartbeats with daemon_heartbeat.
 * - background (cfg.background 1, reconfd): the handler only checks an
 *   estimate and puts it in a one-slot queue (latest wins: one waiting is
 *   counted as superseded when a newer one comes); a planner thread plans
 *   from the queue and a heartbeat thread publishes the status at 1 Hz and
 *   pings the systemd watchdog, also while a plan runs. Every publication
 *   goes through one mutex.
 *
 * With a state directory the mission, the sequence state, the generator
 * and the last decision are written there atomically (temp file, fsync,
 * rename, fsync of the directory) after every accepted mission and every
 * decision, and restored (validated like a message) at open. */
#ifndef RECONF_DAEMON_H
#define RECONF_DAEMON_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "reconf/reconf.h"
#include "sd_notify.h"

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
  int objective;        /* rc_objective_t: what the planner maximises */
  unsigned improve_kicks; /* restarts of the local search (rc_planner_config_t); the
                             library's default unless set */
  uint64_t stall_iterations; /* the tree search's end without a better plan (the same);
                                the library's default unless set */
  int demand_model;     /* rc_demand_model_t: what the planner knows of an uncertain demand */
  double max_age_ms;    /* estimates older (timestamp_us vs now) are refused as stale; 0 = no limit */
  const char *mission_id; /* NULL: any mission on mission_channel; else only this id */
  const char *state_dir;  /* NULL: no state kept */
  int background;         /* planner and heartbeat threads (see above) */
  const atomic_int *stop; /* NULL, or a flag (set by a signal handler): a running plan
                             stops within one iteration and a fallback is sent */
  const sd_notifier_t *notifier; /* NULL, or where WATCHDOG=1 goes (background only) */
  /* mission advice (docs/advice.md): after a decision whose plan's success
   * is below min_success (0 = off), an advice on advice_channel */
  const char *advice_channel;
  double min_success;
  int loss_fraction;        /* the distance bound: 1 a fraction of the mission's distance, 0 m */
  double loss_value;
  unsigned max_added_steps; /* an arrival delay of up to this many steps; 0 = none */
} daemon_config_t;

/* The defaults documented in docs/deployment.md. */
void daemon_config_default(daemon_config_t *cfg);

typedef struct daemon daemon_t;

/* Reserve everything for `scenario`'s system (copied; the planner arena is
 * touched page by page, so a memory cap fails here and not mid-plan),
 * restore the state directory's state if there is one, subscribe on `lcm`
 * (caller-owned, outlives the daemon) and, in background mode, start the
 * threads. NULL with a reason in `why` on failure (a state directory
 * that cannot be written included; a state file that does not pass its
 * checks is ignored, and daemon_state_note says why). */
daemon_t *daemon_open(lcm_t *lcm, const daemon_config_t *cfg, const rc_scenario_t *scenario,
                      char *why, size_t why_size);

/* What daemon_open did with the state directory ("" when nothing). */
const char *daemon_state_note(const daemon_t *d);

/* Background mode: stop the threads (a running plan is cancelled and
 * answered with a fallback when cfg.stop is set, or always when cfg.stop is
 * NULL); idempotent. The counts are final after it. */
void daemon_stop(daemon_t *d);

/* Stop the threads (a running plan is cancelled and answered with a
 * fallback when cfg.stop is set) and release everything. */
void daemon_close(daemon_t *d);

/* The smallest --memory-mib that holds one planner per thread for `cfg` and
 * `scenario`'s system, so that a caller can refuse a too small setting as a
 * bad setting before anything is reserved; 0 when it cannot be computed. */
double daemon_min_memory_mib(const daemon_config_t *cfg, const rc_scenario_t *scenario);

/* Publish the heartbeat (status message). */
void daemon_heartbeat(daemon_t *d);

/* Background mode: the caller's LCM loop calls this every iteration, so the
 * heartbeat thread pings the watchdog only while messages are handled. */
void daemon_loop_alive(daemon_t *d);

/* Background mode: wait up to timeout_ms until no estimate is queued or
 * being planned. 0 when idle. */
int daemon_wait_idle(daemon_t *d, double timeout_ms);

typedef struct {
  uint64_t accepted;
  uint64_t rejected;
  uint64_t decisions;
  uint64_t planned;
  uint64_t fallbacks;
  uint64_t health_received;
  uint64_t missions_received;
  uint64_t rejected_malformed;
  uint64_t rejected_no_mission;
  uint64_t rejected_wrong_mission;
  uint64_t rejected_old_sequence;
  uint64_t rejected_step_backwards;
  uint64_t rejected_other_system;
  uint64_t rejected_invalid;
  uint64_t rejected_mission_unauthorized;
  uint64_t rejected_mission_invalid;
  uint64_t stale;
  uint64_t superseded;
  uint64_t missing; /* sequence gaps between accepted estimates: sent but never received */
  uint64_t deadline_overruns;
  double last_latency_ms;
  double max_latency_ms;
  double last_estimate_age_ms;
  double max_estimate_age_ms;
  int queued;
  int planning;
  char last_error[256];
} daemon_counts_t;

void daemon_counts(daemon_t *d, daemon_counts_t *out);

/* Microseconds since the epoch (the time stamp of outgoing messages). */
int64_t daemon_now_us(void);

#endif
