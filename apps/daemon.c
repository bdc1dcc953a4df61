#define _POSIX_C_SOURCE 200809L /* clock_gettime, fsync, nanosleep */

#include "daemon.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "reconf/clock.h"
#include "reconf/messages.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

#define STATE_FILE "reconfd.state"
#define STATE_MAX_BYTES 8192
#define PATH_BYTES 1024

/* An accepted estimate waiting for (or in) the planner. */
typedef struct {
  int valid;
  int64_t sequence;
  int32_t step;
  int64_t timestamp_us;
  double received_s; /* monotonic */
  uint64_t generation;
  char mission_id[RC_MISSION_ID_MAX];
} job_t;

/* What the state file holds. */
typedef struct {
  char mission_id[RC_MISSION_ID_MAX];
  int64_t session;
  size_t total_steps;
  double speed_mps[RC_MAX_STEPS];
  int has_speed_sd; /* the speed_sds line was there (missions with uncertain speeds) */
  double speed_sd_mps[RC_MAX_STEPS];
  size_t sea_states; /* 0, or the sea_states lines were there */
  double sea_weight[RC_MAX_SEA_STATES], sea_factor[RC_MAX_SEA_STATES];
  int64_t last_sequence;
  int32_t last_step;
  int previous, step_previous;
  rc_rng_t rng, step_rng;
  int32_t decided_step;
  int64_t decided_sequence;
  int decided_configuration;
  int has_history; /* the history lines were there (systems with constraints) */
  rc_history_t history, step_history;
} saved_t;

struct daemon {
  daemon_config_t cfg;
  char pinned_id[RC_MISSION_ID_MAX]; /* cfg.mission_id, copied ("" = any) */
  char state_dir[PATH_BYTES];        /* "" = none */
  char state_note[PATH_BYTES + 600];
  lcm_t *lcm;
  rc_scenario_t scenario; /* its system is the one planned for */
  uint64_t fingerprint;
  int64_t instance;
  atomic_int cancel; /* the planner's stop flag when cfg.stop is NULL */

  pthread_mutex_t lock; /* everything below but the planner's buffers */
  pthread_cond_t wake;  /* a job, or stopping */
  pthread_cond_t idle;  /* no job queued or running */
  pthread_mutex_t publish_lock;
  pthread_mutex_t state_lock; /* the state file */

  /* the session: a mission, from the mission message that started it */
  rc_mission_state_t mission;
  int64_t session;
  uint64_t generation; /* +1 for every new session */
  int restored;
  int64_t last_sequence; /* INT64_MIN: none in this session */
  int32_t last_step;     /* -1: none */
  /* the planner's stream and the step it last decided (a re-sent estimate
   * of that step is planned again from the same stream and previous
   * configuration, so a restart or a lost decision gives the same answer) */
  rc_rng_t rng, step_rng;
  int previous, step_previous;
  int32_t decided_step;
  int64_t decided_sequence;
  int decided_configuration;
  /* the reconfiguration constraints (docs/constraints.md) and the history
   * of this session's own decisions, before the next step and before the
   * step last decided (as previous and step_previous) */
  rc_constraints_t cons;
  rc_history_t history, step_history;

  /* the one-slot queue: pending_set is filled by the LCM thread (under
   * lock), work_set belongs to the planner */
  void *set_mem[2];
  rc_particles_t sets[2];
  rc_particles_t *pending_set, *work_set;
  job_t pending;
  int busy;
  int stopping;

  void *root_mem;
  rc_particles_t root; /* what the planner plans from (particles) */
  void *arena;
  size_t arena_bytes;
  rc_parallel_t *planner;
  rc_plan_t plan;
  rc_decision_storage_t decision_storage;
  rc_alternative_t alternatives[RC_MAX_CONFIGURATIONS]; /* the plan's, for the decision */
  char text[RC_CONFIGURATION_NAME_MAX + 200];
  daemon_counts_t counts;
  double last_quick_beat; /* monotonic */

  lcm_subscription_t *health_sub;
  lcm_subscription_t *mission_sub;
  pthread_t planner_thread, beat_thread;
  int planner_started, beat_started;
  atomic_int beat_stop;
  _Atomic double loop_alive_s;

  /* mission advice (cfg.min_success > 0): the planner thread's */
  rc_advisor_t *advisor;
  rc_advice_t advice;
  rc_advice_storage_t advice_storage;
  double session_distance_m; /* the session's mission as first accepted: what advice
                                accepted since (a lower profile) has given up counts */
};

void daemon_config_default(daemon_config_t *cfg) {
  *cfg = (daemon_config_t){
      .health_channel = "RECONF_HEALTH",
      .mission_channel = "RECONF_MISSION",
      .decision_channel = "RECONF_DECISION",
      .status_channel = "RECONF_STATUS",
      .particles = 100,
      .max_particles = 10000,
      .iterations = 10000,
      /* the apps' default, equal to the default max_age_ms below: a later
       * decision is one on an estimate reconfd would refuse as stale */
      .deadline_ms = RC_DEFAULT_DEADLINE_MS,
      .memory_mib = 64.0,
      .seed = 1,
      .threads = 1,
      .max_age_ms = 1000.0,
      .advice_channel = "RECONF_ADVICE",
      .loss_fraction = 1,
      .loss_value = 0.1,
  };
  rc_planner_config_t pc;
  rc_planner_config_default(&pc, cfg->particles);
  cfg->objective = (int)pc.objective; /* the library's default */
  cfg->improve_kicks = pc.improve_kicks;
  cfg->stall_iterations = pc.stall_iterations;
}

int64_t daemon_now_us(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static double mono_s(void) { return rc_clock_now_s(NULL); }

static const atomic_int *cancel_flag(const daemon_t *d) {
  return d->cfg.stop ? d->cfg.stop : &d->cancel;
}

static int stop_requested(const daemon_t *d) { return atomic_load(cancel_flag(d)) != 0; }

/* ---- status --------------------------------------------------------- */

/* The snapshot is taken under the publish lock, so statuses leave in the
 * order their snapshots were taken: a heartbeat built before a mission was
 * accepted cannot follow the status that says it was (a client would read
 * it as "the daemon lacks the mission", seen on a loaded one-core machine).
 * The publish lock is never taken with d->lock held, so the order
 * publish_lock, then lock cannot deadlock. */
static void publish_status(daemon_t *d) {
  pthread_mutex_lock(&d->publish_lock);
  pthread_mutex_lock(&d->lock);
  const daemon_counts_t c = d->counts;
  char id[RC_MISSION_ID_MAX];
  snprintf(id, sizeof id, "%s", d->mission.known ? d->mission.id : "");
  reconf_status_t s = {
      .timestamp_us = daemon_now_us(),
      .alive = 1,
      .instance = d->instance,
      .accepted = (int64_t)c.accepted,
      .rejected = (int64_t)c.rejected,
      .mission_known = (int8_t)(d->mission.known != 0),
      .mission_id = id,
      .mission_session = d->mission.known ? d->session : 0,
      .mission_steps = d->mission.known ? (int32_t)d->mission.mission.steps : 0,
      .last_sequence = d->last_sequence == INT64_MIN ? -1 : d->last_sequence,
      .restored = (int8_t)(d->restored != 0),
      .health_received = (int64_t)c.health_received,
      .rejected_malformed = (int64_t)c.rejected_malformed,
      .rejected_no_mission = (int64_t)c.rejected_no_mission,
      .rejected_wrong_mission = (int64_t)c.rejected_wrong_mission,
      .rejected_old_sequence = (int64_t)c.rejected_old_sequence,
      .rejected_step_backwards = (int64_t)c.rejected_step_backwards,
      .rejected_other_system = (int64_t)c.rejected_other_system,
      .rejected_invalid = (int64_t)c.rejected_invalid,
      .stale = (int64_t)c.stale,
      .superseded = (int64_t)c.superseded,
      .missing = c.missing > (uint64_t)INT64_MAX ? INT64_MAX : (int64_t)c.missing,
      .queued = d->pending.valid ? 1 : 0,
      .planning = (int8_t)(d->busy != 0),
      .missions_received = (int64_t)c.missions_received,
      .rejected_mission_unauthorized = (int64_t)c.rejected_mission_unauthorized,
      .rejected_mission_invalid = (int64_t)c.rejected_mission_invalid,
      .decisions = (int64_t)c.decisions,
      .planned = (int64_t)c.planned,
      .fallbacks = (int64_t)c.fallbacks,
      .deadline_overruns = (int64_t)c.deadline_overruns,
      .last_latency_ms = c.last_latency_ms,
      .max_latency_ms = c.max_latency_ms,
      .last_estimate_age_ms = c.last_estimate_age_ms,
      .max_estimate_age_ms = c.max_estimate_age_ms,
  };
  char last_error[sizeof c.last_error];
  memcpy(last_error, c.last_error, sizeof last_error);
  s.last_error = last_error;
  pthread_mutex_unlock(&d->lock);
  reconf_status_t_publish(d->lcm, d->cfg.status_channel, &s);
  pthread_mutex_unlock(&d->publish_lock);
}

void daemon_heartbeat(daemon_t *d) { publish_status(d); }

/* A status at once (after a rejection or an accepted mission); in
 * background mode at most one per 10 ms, the 1 Hz heartbeat carries the
 * rest. Called without the lock. */
static void quick_status(daemon_t *d) {
  if (d->cfg.background) {
    const double now = mono_s();
    pthread_mutex_lock(&d->lock);
    const int due = now - d->last_quick_beat >= 0.01;
    if (due) {
      d->last_quick_beat = now;
    }
    pthread_mutex_unlock(&d->lock);
    if (!due) {
      return;
    }
  }
  publish_status(d);
}

/* Count a rejection under `counter` and say why (called with the lock held). */
static void reject_locked(daemon_t *d, uint64_t *counter, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(d->counts.last_error, sizeof d->counts.last_error, fmt, ap);
  va_end(ap);
  d->counts.rejected++;
  if (counter) {
    (*counter)++;
  }
}

/* ---- the state file ----------------------------------------------------- */

static void save_snapshot_locked(const daemon_t *d, saved_t *s) {
  memset(s, 0, sizeof *s);
  snprintf(s->mission_id, sizeof s->mission_id, "%s", d->mission.id);
  s->session = d->session;
  s->total_steps = d->mission.mission.steps;
  memcpy(s->speed_mps, d->mission.mission.speed_mps, sizeof s->speed_mps);
  memcpy(s->speed_sd_mps, d->mission.mission.speed_sd_mps, sizeof s->speed_sd_mps);
  for (size_t t = 0; t < s->total_steps; t++) {
    s->has_speed_sd |= s->speed_sd_mps[t] > 0.0;
  }
  s->sea_states = d->mission.mission.sea_states;
  memcpy(s->sea_weight, d->mission.mission.sea_weight, sizeof s->sea_weight);
  memcpy(s->sea_factor, d->mission.mission.sea_factor, sizeof s->sea_factor);
  s->last_sequence = d->last_sequence;
  s->last_step = d->last_step;
  s->previous = d->previous;
  s->step_previous = d->step_previous;
  s->rng = d->rng;
  s->step_rng = d->step_rng;
  s->decided_step = d->decided_step;
  s->decided_sequence = d->decided_sequence;
  s->decided_configuration = d->decided_configuration;
  s->has_history = d->cons.active;
  s->history = d->history;
  s->step_history = d->step_history;
}

static int write_all(int fd, const char *buf, size_t len) {
  while (len > 0) {
    const ssize_t n = write(fd, buf, len);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      return -1;
    }
    buf += n;
    len -= (size_t)n;
  }
  return 0;
}

static void format_rng(char *buf, size_t size, const rc_rng_t *r) {
  snprintf(buf, size, "%016" PRIx64 " %016" PRIx64 " %016" PRIx64 " %016" PRIx64 " %a %d",
           r->s[0], r->s[1], r->s[2], r->s[3], r->spare_normal, r->has_spare);
}

/* The settings that decide the planner's stream: a state written with
 * others restores the mission but not the stream. */
static uint64_t settings_key(const daemon_config_t *cfg) {
  uint64_t h = 1469598103934665603ULL;
  const uint64_t v[] = {cfg->seed, cfg->particles, cfg->threads, cfg->iterations,
                        (uint64_t)(cfg->deadline_ms * 1000.0)};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
    h = (h ^ v[i]) * 1099511628211ULL;
  }
  return h;
}

/* "KEY SWITCHES RUN_0 ... RUN_{units-1}\n" of a constraints history (its last
 * configuration is the previous line's); the length written, 0 when it does
 * not fit. */
static int format_history(char *buf, size_t size, const char *key, const rc_history_t *h,
                          size_t units) {
  int n = snprintf(buf, size, "%s %u", key, h->switches);
  for (size_t u = 0; u < units && n > 0 && (size_t)n < size; u++) {
    n += snprintf(buf + n, size - (size_t)n, " %u", (unsigned)h->run[u]);
  }
  n += n > 0 && (size_t)n < size ? snprintf(buf + n, size - (size_t)n, "\n") : 0;
  return n > 0 && (size_t)n < size ? n : 0;
}

/* Write the state atomically: temp file, fsync, rename, fsync of the
 * directory. 0, or -1 with the reason in why. */
static int state_write(daemon_t *d, const saved_t *s, char *why, size_t why_size) {
  char buf[STATE_MAX_BYTES], rng[160], step_rng[160];
  format_rng(rng, sizeof rng, &s->rng);
  format_rng(step_rng, sizeof step_rng, &s->step_rng);
  int n = snprintf(buf, sizeof buf,
                   "reconfd-state 1\nfingerprint %016" PRIx64 "\nsettings %016" PRIx64
                   "\nmission_id %s\nsession %" PRId64 "\ntotal_steps %zu\nspeeds",
                   d->fingerprint, settings_key(&d->cfg), s->mission_id, s->session,
                   s->total_steps);
  for (size_t t = 0; t < s->total_steps && n > 0 && (size_t)n < sizeof buf; t++) {
    n += snprintf(buf + n, sizeof buf - (size_t)n, " %a", s->speed_mps[t]);
  }
  if (s->has_speed_sd && n > 0 && (size_t)n < sizeof buf) {
    /* only with uncertain speeds: the files of known missions stay as they were */
    n += snprintf(buf + n, sizeof buf - (size_t)n, "\nspeed_sds");
    for (size_t t = 0; t < s->total_steps && n > 0 && (size_t)n < sizeof buf; t++) {
      n += snprintf(buf + n, sizeof buf - (size_t)n, " %a", s->speed_sd_mps[t]);
    }
  }
  if (s->sea_states > 0 && n > 0 && (size_t)n < sizeof buf) { /* likewise */
    n += snprintf(buf + n, sizeof buf - (size_t)n, "\nsea_states %zu\nsea_state_weights",
                  s->sea_states);
    for (size_t k = 0; k < s->sea_states && n > 0 && (size_t)n < sizeof buf; k++) {
      n += snprintf(buf + n, sizeof buf - (size_t)n, " %a", s->sea_weight[k]);
    }
    n += n > 0 && (size_t)n < sizeof buf ? snprintf(buf + n, sizeof buf - (size_t)n,
                                                    "\nsea_state_speed_factors") : 0;
    for (size_t k = 0; k < s->sea_states && n > 0 && (size_t)n < sizeof buf; k++) {
      n += snprintf(buf + n, sizeof buf - (size_t)n, " %a", s->sea_factor[k]);
    }
  }
  if (n > 0 && (size_t)n < sizeof buf) {
    n += snprintf(buf + n, sizeof buf - (size_t)n,
                  "\nlast_sequence %" PRId64 "\nlast_step %d\nprevious %d\nrng %s\n"
                  "step_rng %s\nstep_previous %d\ndecided_step %d\ndecided_sequence %" PRId64
                  "\ndecided_configuration %d\n",
                  s->last_sequence, s->last_step, s->previous, rng, step_rng, s->step_previous,
                  s->decided_step, s->decided_sequence, s->decided_configuration);
  }
  if (s->has_history && n > 0 && (size_t)n < sizeof buf) {
    /* only with constraints: the files of systems without them stay as they were */
    n += format_history(buf + n, sizeof buf - (size_t)n, "history", &s->history, d->cons.units);
    n += format_history(buf + n, sizeof buf - (size_t)n, "step_history", &s->step_history,
                        d->cons.units);
  }
  if (n > 0 && (size_t)n < sizeof buf) {
    n += snprintf(buf + n, sizeof buf - (size_t)n, "end\n");
  }
  if (n <= 0 || (size_t)n >= sizeof buf) {
    snprintf(why, why_size, "state too long");
    return -1;
  }
  char path[PATH_BYTES + 32], tmp[PATH_BYTES + 32];
  snprintf(path, sizeof path, "%s/%s", d->state_dir, STATE_FILE);
  snprintf(tmp, sizeof tmp, "%s/%s.tmp", d->state_dir, STATE_FILE);
  pthread_mutex_lock(&d->state_lock);
  int rc = -1;
  const char *what = "open";
  int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd >= 0) {
    what = "write";
    if (write_all(fd, buf, (size_t)n) == 0) {
      what = "fsync";
      if (fsync(fd) == 0) {
        rc = 0;
      }
    }
    if (close(fd) != 0 && rc == 0) {
      what = "close";
      rc = -1;
    }
  }
  if (rc == 0) {
    what = "rename";
    rc = rename(tmp, path);
  }
  if (rc == 0) {
    what = "fsync of the directory";
    int dfd = open(d->state_dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    rc = dfd >= 0 && fsync(dfd) == 0 ? 0 : -1;
    if (dfd >= 0) {
      close(dfd);
    }
  }
  if (rc != 0) {
    snprintf(why, why_size, "state %s (%s): %s", path, what, strerror(errno));
  }
  pthread_mutex_unlock(&d->state_lock);
  return rc;
}

/* Write the state after a change; a failure is said in the status. */
static void save_state(daemon_t *d) {
  if (d->state_dir[0] == '\0') {
    return;
  }
  saved_t s;
  pthread_mutex_lock(&d->lock);
  const int known = d->mission.known;
  save_snapshot_locked(d, &s);
  pthread_mutex_unlock(&d->lock);
  char why[256];
  if (known && state_write(d, &s, why, sizeof why) != 0) {
    pthread_mutex_lock(&d->lock);
    snprintf(d->counts.last_error, sizeof d->counts.last_error, "%s", why);
    pthread_mutex_unlock(&d->lock);
  }
}

/* One "key value" line of a state file; the value must follow exactly. */
static const char *expect_key(const char **p, const char *key) {
  const size_t len = strlen(key);
  if (strncmp(*p, key, len) != 0 || (*p)[len] != ' ') {
    return NULL;
  }
  const char *value = *p + len + 1;
  const char *eol = strchr(value, '\n');
  if (eol == NULL) {
    return NULL;
  }
  *p = eol + 1;
  return value;
}

static int parse_i64(const char *s, int64_t lo, int64_t hi, int64_t *out, const char **end) {
  char *e = NULL;
  errno = 0;
  const long long v = strtoll(s, &e, 10);
  if (e == s || errno != 0 || v < lo || v > hi) {
    return -1;
  }
  *out = v;
  *end = e;
  return 0;
}

static int parse_u64_hex(const char *s, uint64_t *out, const char **end) {
  char *e = NULL;
  errno = 0;
  if (!((s[0] >= '0' && s[0] <= '9') || (s[0] >= 'a' && s[0] <= 'f'))) {
    return -1;
  }
  const unsigned long long v = strtoull(s, &e, 16);
  if (e == s || errno != 0 || e - s != 16) {
    return -1;
  }
  *out = v;
  *end = e;
  return 0;
}

static int parse_int_line(const char **p, const char *key, int64_t lo, int64_t hi, int64_t *out) {
  const char *v = expect_key(p, key), *end = NULL;
  return v && parse_i64(v, lo, hi, out, &end) == 0 && *end == '\n' ? 0 : -1;
}

/* A format_history line: switches 0..RC_MAX_STEPS, `units` runs 1..RC_RUN_LONG. */
static int parse_history_line(const char **p, const char *key, size_t units, rc_history_t *h) {
  const char *v = expect_key(p, key), *end = NULL;
  int64_t x = 0;
  if (v == NULL || !isdigit((unsigned char)v[0]) || parse_i64(v, 0, RC_MAX_STEPS, &x, &end) != 0) {
    return -1;
  }
  rc_history_start(h, -1);
  h->switches = (unsigned)x;
  for (size_t u = 0; u < units; u++) { /* one space, then digits: nothing from the next line */
    if (*end != ' ' || !isdigit((unsigned char)end[1]) ||
        parse_i64(end + 1, 1, RC_RUN_LONG, &x, &end) != 0) {
      return -1;
    }
    h->run[u] = (uint8_t)x;
  }
  if (*end != '\n') {
    return -1;
  }
  *p = end + 1;
  return 0;
}

static int parse_rng_line(const char **p, const char *key, rc_rng_t *r) {
  const char *v = expect_key(p, key), *end = NULL;
  if (v == NULL) {
    return -1;
  }
  uint64_t any = 0;
  for (int i = 0; i < 4; i++) {
    if (parse_u64_hex(v, &r->s[i], &end) != 0 || *end != ' ') {
      return -1;
    }
    any |= r->s[i];
    v = end + 1;
  }
  char *e = NULL;
  r->spare_normal = strtod(v, &e);
  if (e == v || *e != ' ' || !isfinite(r->spare_normal)) {
    return -1;
  }
  v = e + 1;
  int64_t spare = 0;
  if (parse_i64(v, 0, 1, &spare, &end) != 0 || *end != '\n') {
    return -1;
  }
  r->has_spare = (int)spare;
  return any != 0 ? 0 : -1; /* the generator's state is never all zero */
}

/* "KEY X_0 ... X_{n-1}\n": exactly n finite values of at least 0, one space
 * before each (the range of a speed, its standard deviation, a sea state's
 * weight and factor; the mission's own checks follow in state_restore). */
static int parse_values_line(const char **p, const char *key, size_t n, double *out) {
  const char *v = expect_key(p, key);
  if (v == NULL) {
    return -1;
  }
  v--; /* each value after a space */
  for (size_t t = 0; t < n; t++) {
    char *e = NULL;
    if (*v != ' ' || isspace((unsigned char)v[1])) { /* strtod would skip to the next line */
      return -1;
    }
    out[t] = strtod(v + 1, &e);
    if (e == v + 1 || !isfinite(out[t]) || out[t] < 0.0) {
      return -1;
    }
    v = e;
  }
  return *v == '\n' ? 0 : -1;
}

/* Parse and check a state file's text into *s. 0, or -1 with why.
 * *same_settings is whether the planner's stream may be restored. */
static int state_parse(const daemon_t *d, const char *text, saved_t *s, int *same_settings,
                       char *why, size_t why_size) {
  const rc_system_t *sys = &d->scenario.system;
  const char *p = text, *v = NULL, *end = NULL;
  int64_t x = 0;
  memset(s, 0, sizeof *s);
#define BAD(what)                                                                         \
  do {                                                                                    \
    snprintf(why, why_size, "%s", what);                                                  \
    return -1;                                                                            \
  } while (0)
  if (strncmp(p, "reconfd-state 1\n", 16) != 0) {
    BAD("not a reconfd state file (version 1)");
  }
  p += 16;
  uint64_t fp = 0, key = 0;
  if (!(v = expect_key(&p, "fingerprint")) || parse_u64_hex(v, &fp, &end) || *end != '\n') {
    BAD("bad fingerprint line");
  }
  if (fp != d->fingerprint) {
    snprintf(why, why_size, "written for another system (fingerprint %016" PRIx64 ", this one %016" PRIx64 ")",
             fp, d->fingerprint);
    return -1;
  }
  if (!(v = expect_key(&p, "settings")) || parse_u64_hex(v, &key, &end) || *end != '\n') {
    BAD("bad settings line");
  }
  *same_settings = key == settings_key(&d->cfg);
  if (!(v = expect_key(&p, "mission_id"))) {
    BAD("bad mission_id line");
  }
  const char *eol = strchr(v, '\n');
  const size_t id_len = (size_t)(eol - v);
  if (id_len == 0 || id_len >= sizeof s->mission_id) {
    BAD("mission_id empty or too long");
  }
  for (size_t i = 0; i < id_len; i++) {
    if ((unsigned char)v[i] < 0x20 || v[i] == 0x7f) {
      BAD("mission_id has a control character");
    }
  }
  memcpy(s->mission_id, v, id_len);
  if (parse_int_line(&p, "session", INT64_MIN, INT64_MAX, &s->session) ||
      parse_int_line(&p, "total_steps", 1, RC_MAX_STEPS, &x)) {
    BAD("bad session or total_steps");
  }
  s->total_steps = (size_t)x;
  if (parse_values_line(&p, "speeds", s->total_steps, s->speed_mps) != 0) {
    BAD("bad speeds line: not total_steps finite speeds of at least 0");
  }
  if (strncmp(p, "speed_sds ", 10) == 0) {
    if (parse_values_line(&p, "speed_sds", s->total_steps, s->speed_sd_mps) != 0) {
      BAD("bad speed_sds line: not total_steps finite standard deviations of at least 0");
    }
    s->has_speed_sd = 1;
  }
  if (strncmp(p, "sea_states ", 11) == 0) {
    if (parse_int_line(&p, "sea_states", 1, RC_MAX_SEA_STATES, &x) ||
        parse_values_line(&p, "sea_state_weights", (size_t)x, s->sea_weight) ||
        parse_values_line(&p, "sea_state_speed_factors", (size_t)x, s->sea_factor)) {
      _Static_assert(RC_MAX_SEA_STATES == 8, "the message below says 1..8");
      BAD("bad sea_states lines: a count of 1..8, then that many weights and factors");
    }
    s->sea_states = (size_t)x;
  }
  const int64_t configs = (int64_t)sys->configurations;
  const int64_t steps = (int64_t)s->total_steps;
  int64_t last_step = 0, previous = 0, step_previous = 0, decided_step = 0, decided_config = 0;
  if (parse_int_line(&p, "last_sequence", INT64_MIN, INT64_MAX, &s->last_sequence) ||
      parse_int_line(&p, "last_step", -1, steps - 1, &last_step) ||
      parse_int_line(&p, "previous", -1, configs - 1, &previous) ||
      parse_rng_line(&p, "rng", &s->rng) || parse_rng_line(&p, "step_rng", &s->step_rng) ||
      parse_int_line(&p, "step_previous", -1, configs - 1, &step_previous) ||
      parse_int_line(&p, "decided_step", -1, steps - 1, &decided_step) ||
      parse_int_line(&p, "decided_sequence", INT64_MIN, INT64_MAX, &s->decided_sequence) ||
      parse_int_line(&p, "decided_configuration", -1, configs - 1, &decided_config)) {
    BAD("a sequence, step, configuration or generator line is missing or out of range");
  }
  if (d->cons.active && strncmp(p, "history ", 8) == 0) {
    if (parse_history_line(&p, "history", d->cons.units, &s->history) ||
        parse_history_line(&p, "step_history", d->cons.units, &s->step_history)) {
      BAD("a history line is malformed or out of range");
    }
    s->has_history = 1;
  }
  if (strcmp(p, "end\n") != 0) {
    BAD("no end line, or bytes after it");
  }
#undef BAD
  s->last_step = (int32_t)last_step;
  s->previous = (int)previous;
  s->step_previous = (int)step_previous;
  s->decided_step = (int32_t)decided_step;
  s->decided_configuration = (int)decided_config;
  s->history.last = s->previous;
  s->step_history.last = s->step_previous;
  return 0;
}

/* Restore the state file if there is one (checked like a message). */
static void state_restore(daemon_t *d) {
  char path[PATH_BYTES + 32];
  snprintf(path, sizeof path, "%s/%s", d->state_dir, STATE_FILE);
  int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    snprintf(d->state_note, sizeof d->state_note, errno == ENOENT ? "no state yet in %s"
                                                                   : "state %s ignored: %s",
             errno == ENOENT ? d->state_dir : path, strerror(errno));
    return;
  }
  struct stat st;
  char text[STATE_MAX_BYTES + 1];
  ssize_t got = -1;
  if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size <= STATE_MAX_BYTES) {
    got = read(fd, text, STATE_MAX_BYTES);
  }
  close(fd);
  if (got <= 0 || memchr(text, '\0', (size_t)got) != NULL) {
    snprintf(d->state_note, sizeof d->state_note,
             "state %s ignored: not a regular file of at most %d bytes of text", path,
             STATE_MAX_BYTES);
    return;
  }
  text[got] = '\0';
  saved_t s;
  int same_settings = 0;
  char why[200];
  if (state_parse(d, text, &s, &same_settings, why, sizeof why) != 0) {
    snprintf(d->state_note, sizeof d->state_note, "state %s ignored: %s", path, why);
    return;
  }
  /* the mission goes through the same checks as a mission message */
  reconf_mission_t m = {.timestamp_us = s.session, .mission_id = s.mission_id,
                        .total_steps = (int32_t)s.total_steps, .first_step = 0,
                        .speed_count = (int32_t)s.total_steps, .speed_mps = s.speed_mps,
                        .speed_sd_count = s.has_speed_sd ? (int32_t)s.total_steps : 0,
                        .speed_sd_mps = s.speed_sd_mps,
                        .sea_state_count = (int32_t)s.sea_states,
                        .sea_state_weight = s.sea_weight,
                        .sea_state_speed_factor = s.sea_factor};
  rc_mission_state_t fresh;
  memset(&fresh, 0, sizeof fresh);
  if (d->pinned_id[0] && strcmp(s.mission_id, d->pinned_id) != 0) {
    snprintf(d->state_note, sizeof d->state_note,
             "state %s ignored: its mission '%s' is not --mission-id '%s'", path, s.mission_id,
             d->pinned_id);
    return;
  }
  if (rc_message_mission_apply_form(&fresh, &m, d->scenario.mission_form, &d->scenario.vessel,
                                    &d->scenario.system, why,
                               sizeof why) != RC_OK) {
    snprintf(d->state_note, sizeof d->state_note, "state %s ignored: its mission: %s", path,
             why);
    return;
  }
  d->mission = fresh;
  d->session = s.session;
  d->session_distance_m = rc_advice_distance_m(&fresh.mission, 0, RC_ADVICE_DEFAULT_STEP_S);
  d->generation++;
  d->restored = 1;
  d->last_sequence = s.last_sequence;
  d->last_step = s.last_step;
  if (same_settings) {
    d->previous = s.previous;
    d->step_previous = s.step_previous;
    d->rng = s.rng;
    d->step_rng = s.step_rng;
    d->decided_step = s.decided_step;
    d->decided_sequence = s.decided_sequence;
    d->decided_configuration = s.decided_configuration;
    if (s.has_history) { /* else plan_job rebuilds it from the previous configuration */
      d->history = s.history;
      d->step_history = s.step_history;
    }
  }
  snprintf(d->state_note, sizeof d->state_note,
           "restored mission '%s' (%zu steps, last sequence %" PRId64 ", last decided step %d)%s",
           s.mission_id, s.total_steps, s.last_sequence, (int)s.decided_step,
           same_settings ? "" : "; planner settings changed, its stream starts from --seed");
}

const char *daemon_state_note(const daemon_t *d) { return d->state_note; }

/* ---- planning ---------------------------------------------------------- */

static void publish_decision(daemon_t *d, const rc_plan_t *plan, int fallback, const job_t *job,
                             int32_t code, const char *text) {
  reconf_decision_t msg;
  rc_message_decision_fill(&msg, &d->decision_storage, &d->scenario.system, plan, fallback,
                           job->mission_id, job->step, job->sequence, daemon_now_us(), code,
                           text);
  if (plan != NULL) { /* the root's alternatives (docs/planner.md, "Explaining a decision") */
    const size_t n =
        rc_parallel_root_alternatives(d->planner, d->alternatives, RC_MAX_CONFIGURATIONS);
    rc_message_decision_explain(&msg, &d->decision_storage, d->alternatives, n);
  }
  pthread_mutex_lock(&d->publish_lock);
  const int failed = reconf_decision_t_publish(d->lcm, d->cfg.decision_channel, &msg) != 0;
  pthread_mutex_unlock(&d->publish_lock);
  if (failed) {
    pthread_mutex_lock(&d->lock);
    snprintf(d->counts.last_error, sizeof d->counts.last_error, "publishing a decision failed");
    pthread_mutex_unlock(&d->lock);
  }
}

static int is_stale(const daemon_t *d, int64_t timestamp_us, int64_t now_us, double *age_ms) {
  /* In double: a hostile time stamp (INT64_MIN) must not overflow the difference. */
  *age_ms = ((double)now_us - (double)timestamp_us) / 1000.0;
  return d->cfg.max_age_ms > 0.0 && fabs(*age_ms) > d->cfg.max_age_ms;
}

/* The advice's planner stream for a step: --seed with this, plus the step
 * (the decisions' own stream is left alone). */
#define ADVICE_STREAM 0x6164766963652121ULL /* "advice!!", as reconf-sim's */

/* After a planned decision: advice when its plan's success is below
 * min_success, on the advice channel (docs/advice.md). */
static void advise_job(daemon_t *d, const rc_particles_t *root, const rc_mission_t *mission,
                       const job_t *job, int previous, const rc_history_t *history) {
  const double now_m = rc_advice_distance_m(mission, 0, rc_advisor_config(d->advisor)->step_s);
  pthread_mutex_lock(&d->lock);
  const int current = job->generation == d->generation; /* not a mission replaced meanwhile */
  const double session_m = d->session_distance_m;
  pthread_mutex_unlock(&d->lock);
  if (!current) {
    return;
  }
  (void)rc_advisor_set_max_loss(d->advisor, d->cfg.loss_fraction
                                                ? d->cfg.loss_value * session_m
                                                : d->cfg.loss_value); /* checked at open */
  const rc_advice_request_t req = {
      .root = root, .mission = mission, .step = (size_t)job->step, .previous = previous,
      .plan = &d->plan, .seed = (d->cfg.seed ^ ADVICE_STREAM) + (uint64_t)job->step,
      .given_up_m = session_m > now_m ? session_m - now_m : 0.0,
      .history = d->cons.active ? history : NULL};
  rc_status_t st = rc_advice_seek(d->advisor, d->planner, &req, &d->advice);
  if (st != RC_OK || !d->advice.sought) {
    if (st != RC_OK) {
      pthread_mutex_lock(&d->lock);
      snprintf(d->counts.last_error, sizeof d->counts.last_error, "advice failed: %s",
               rc_strerror(st));
      pthread_mutex_unlock(&d->lock);
    }
    return;
  }
  reconf_advice_t msg;
  rc_message_advice_fill(&msg, &d->advice_storage, &d->scenario.system, &d->advice,
                         job->mission_id, job->sequence, daemon_now_us());
  pthread_mutex_lock(&d->publish_lock);
  const int failed = reconf_advice_t_publish(d->lcm, d->cfg.advice_channel, &msg) != 0;
  pthread_mutex_unlock(&d->publish_lock);
  if (failed) {
    pthread_mutex_lock(&d->lock);
    snprintf(d->counts.last_error, sizeof d->counts.last_error, "publishing an advice failed");
    pthread_mutex_unlock(&d->lock);
  }
}

/* Plan for the job in work_set (the lock is not held) and answer. */
static void plan_job(daemon_t *d, const job_t *job) {
  const rc_system_t *sys = &d->scenario.system;
  const double dequeued_s = mono_s();
  pthread_mutex_lock(&d->lock);
  rc_mission_t mission = d->mission.mission;
  const int same_step = job->generation == d->generation && job->step == d->decided_step;
  rc_rng_t rng = same_step ? d->step_rng : d->rng;
  const rc_rng_t rng_at_start = rng;
  const int previous = same_step ? d->step_previous : d->previous;
  rc_history_t history = same_step ? d->step_history : d->history;
  if (history.last != previous) { /* restored from a state file: only previous is known */
    rc_history_start(&history, previous);
  }
  pthread_mutex_unlock(&d->lock);

  rc_status_t st = RC_OK;
  const rc_particles_t *root = d->work_set;
  int uniform = 1;
  for (size_t i = 1; i < root->count; i++) {
    uniform = uniform && root->weight[i] == root->weight[0];
  }
  if (root->count != d->cfg.particles || !uniform) {
    st = rc_particles_resample(&d->root, d->work_set, d->cfg.particles, &rng, NULL);
    root = &d->root;
  }
  if (st == RC_OK && d->cons.active) {
    st = rc_parallel_set_history(d->planner, &history);
  }
  if (d->cfg.demand_model == RC_DEMAND_MODEL_MEAN) { /* as reconf-sim's rc_sim_decide */
    const rc_mission_t given = mission; /* the copy taken under the lock */
    rc_mission_mean(&mission, &given);
  } else if (st == RC_OK && rc_mission_uncertain(&mission, (size_t)job->step)) {
    rc_mission_draw(&mission, rc_rng_next(&rng), d->cfg.particles);
  }
  if (st == RC_OK && !stop_requested(d)) {
    st = rc_parallel_plan(d->planner, root, &mission, (size_t)job->step, previous, &rng,
                          &d->plan);
  } else if (st == RC_OK) {
    st = RC_E_CANCELLED;
  }
  const int cancelled = stop_requested(d) && (st == RC_E_CANCELLED || (st == RC_OK && d->plan.stats.cancelled));
  int32_t code = 0;
  int chosen = -1;
  if (st == RC_OK && !cancelled) {
    chosen = d->plan.chosen;
    snprintf(d->text, sizeof d->text, "planned");
  } else {
    chosen = rc_system_fallback(sys, (size_t)job->step);
    if (chosen >= 0 && d->cons.active) { /* where the constraints forbid it: stay, or ... */
      uint16_t allowed[RC_MAX_CONFIGURATIONS];
      const size_t count = rc_system_allowed_list(sys, (size_t)job->step, allowed);
      chosen = rc_constraints_pick(&d->cons, &history, allowed, count, chosen);
    }
    char name[RC_CONFIGURATION_NAME_MAX] = "none";
    if (chosen >= 0) {
      rc_system_configuration_name(sys, (size_t)chosen, name, sizeof name);
    }
    if (cancelled) {
      code = 3;
      snprintf(d->text, sizeof d->text, "fallback to %s: reconfd is stopping", name);
    } else {
      code = st == RC_E_DEADLINE ? 2 : 1;
      snprintf(d->text, sizeof d->text, "fallback to %s: planning failed: %s", name,
               rc_strerror(st));
    }
  }

  const double end_s = mono_s();
  pthread_mutex_lock(&d->lock);
  if (!cancelled && job->generation == d->generation) {
    /* a cancelled plan, or one of a mission replaced meanwhile, leaves the
     * stream as it was */
    d->rng = rng;
    {
      d->step_rng = rng_at_start;
      d->step_previous = previous;
      d->previous = chosen;
      d->step_history = history;
      rc_history_push(&d->cons, &history, chosen);
      d->history = history;
      d->decided_step = job->step;
      d->decided_sequence = job->sequence;
      d->decided_configuration = chosen;
    }
  }
  daemon_counts_t *c = &d->counts;
  c->decisions++;
  if (code == 0) {
    c->planned++;
  } else {
    c->fallbacks++;
    const size_t len = strnlen(d->text, sizeof c->last_error - 1);
    memcpy(c->last_error, d->text, len);
    c->last_error[len] = '\0';
  }
  double age_ms = 0.0;
  (void)is_stale(d, job->timestamp_us, daemon_now_us(), &age_ms);
  c->last_latency_ms = (end_s - job->received_s) * 1000.0;
  c->max_latency_ms = fmax(c->max_latency_ms, c->last_latency_ms);
  c->last_estimate_age_ms = age_ms;
  c->max_estimate_age_ms = fmax(c->max_estimate_age_ms, age_ms);
  const double took_ms = (end_s - dequeued_s) * 1000.0;
  if (d->cfg.deadline_ms > 0.0 && took_ms > d->cfg.deadline_ms * 1.1 + 1.0) {
    c->deadline_overruns++;
  }
  pthread_mutex_unlock(&d->lock);
  if (!cancelled) {
    save_state(d); /* before the decision leaves: a restart then replans the same step */
  }
  publish_decision(d, code == 0 ? &d->plan : NULL, chosen, job, code, d->text);
  if (code == 0 && d->advisor != NULL) {
    advise_job(d, root, &mission, job, previous, &history); /* after the decision: it does not wait */
  }
}

/* Take the queued estimate, if any, and answer it. 0 when none was queued. */
static int process_one(daemon_t *d) {
  pthread_mutex_lock(&d->lock);
  if (!d->pending.valid) {
    pthread_mutex_unlock(&d->lock);
    return 0;
  }
  rc_particles_t *t = d->pending_set;
  d->pending_set = d->work_set;
  d->work_set = t;
  const job_t job = d->pending;
  d->pending.valid = 0;
  d->busy = 1;
  double age_ms = 0.0;
  const int stale = is_stale(d, job.timestamp_us, daemon_now_us(), &age_ms);
  if (stale) { /* it waited too long */
    reject_locked(d, &d->counts.stale,
                  "health estimate %" PRId64 " (step %d) went stale in the queue: %.0f ms old, "
                  "the limit is %.0f ms (--max-age-ms)",
                  job.sequence, job.step + 1, age_ms, d->cfg.max_age_ms);
  }
  pthread_mutex_unlock(&d->lock);
  if (stale) {
    quick_status(d);
  } else {
    plan_job(d, &job);
  }
  pthread_mutex_lock(&d->lock);
  d->busy = 0;
  pthread_cond_broadcast(&d->idle);
  pthread_mutex_unlock(&d->lock);
  return 1;
}

static void *planner_main(void *arg) {
  daemon_t *d = arg;
  pthread_mutex_lock(&d->lock);
  while (!d->stopping) {
    if (!d->pending.valid) {
      pthread_cond_wait(&d->wake, &d->lock);
      continue;
    }
    pthread_mutex_unlock(&d->lock);
    process_one(d);
    pthread_mutex_lock(&d->lock);
  }
  pthread_mutex_unlock(&d->lock);
  return NULL;
}

static void sleep_s(double s) {
  struct timespec ts = {.tv_sec = (time_t)s, .tv_nsec = (long)((s - (double)(time_t)s) * 1e9)};
  while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

void daemon_loop_alive(daemon_t *d) { atomic_store(&d->loop_alive_s, mono_s()); }

/* 1 Hz status and the watchdog, also while a plan runs. The watchdog is
 * pinged only while the LCM loop turns (daemon_loop_alive). */
static void *beat_main(void *arg) {
  daemon_t *d = arg;
  const sd_notifier_t *n = d->cfg.notifier;
  const double watchdog_s = n && n->fd >= 0 ? n->watchdog_s : 0.0;
  const double ping_every = watchdog_s > 0.0 ? fmin(watchdog_s / 4.0, 1.0) : 0.0;
  double last_beat = -1e9, last_ping = -1e9;
  while (!atomic_load(&d->beat_stop)) {
    const double now = mono_s();
    if (now - last_beat >= 1.0) {
      publish_status(d);
      last_beat = now;
    }
    if (ping_every > 0.0 && now - last_ping >= ping_every) {
      const double loop_age = now - atomic_load(&d->loop_alive_s);
      if (loop_age < watchdog_s / 2.0) {
        sd_notifier_send(n, "WATCHDOG=1");
      }
      last_ping = now;
    }
    sleep_s(0.02);
  }
  return NULL;
}

int daemon_wait_idle(daemon_t *d, double timeout_ms) {
  const double end = mono_s() + timeout_ms / 1000.0;
  pthread_mutex_lock(&d->lock);
  while ((d->pending.valid || d->busy) && mono_s() < end) {
    pthread_mutex_unlock(&d->lock);
    sleep_s(0.001);
    pthread_mutex_lock(&d->lock);
  }
  const int idle = !d->pending.valid && !d->busy;
  pthread_mutex_unlock(&d->lock);
  return idle ? 0 : -1;
}

/* ---- messages ---------------------------------------------------------- */

static void on_health(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  (void)channel;
  daemon_t *d = user;
  char why[224];
  reconf_health_estimate_t h;
  const double received_s = mono_s();
  /* The structure (type, lengths, counts) is checked on the raw bytes, so a
   * hostile count never reaches lcm-gen's allocator. */
  const rc_status_t dst = rc_message_health_decode(rbuf->data, rbuf->data_size,
                                                   d->cfg.max_particles, &h, why, sizeof why);
  pthread_mutex_lock(&d->lock);
  daemon_counts_t *c = &d->counts;
  c->health_received++;
  int accepted = 0;
  double age_ms = 0.0;
  if (dst != RC_OK) {
    reject_locked(d, &c->rejected_malformed, "health estimate refused before decoding: %s", why);
    pthread_mutex_unlock(&d->lock);
    quick_status(d);
    return;
  }
  const rc_system_t *sys = &d->scenario.system;
  if (!d->mission.known) {
    reject_locked(d, &c->rejected_no_mission,
                  "health estimate rejected: no mission known yet (send the mission first)");
  } else if (strcmp(h.mission_id, d->mission.id) != 0) {
    reject_locked(d, &c->rejected_wrong_mission,
                  "health estimate rejected: mission_id '%.63s' is not the known mission '%s'",
                  h.mission_id, d->mission.id);
  } else if ((uint64_t)h.system_fingerprint != d->fingerprint ||
             h.state_dim != (int32_t)sys->state_dim || h.param_dim != (int32_t)sys->param_dim) {
    (void)rc_message_health_read(&h, &d->mission, sys, INT64_MIN, d->pending_set, why,
                                 sizeof why); /* fails, saying which */
    reject_locked(d, &c->rejected_other_system, "health estimate rejected: %s", why);
  } else if (h.sequence <= d->last_sequence) {
    reject_locked(d, &c->rejected_old_sequence,
                  "health estimate rejected: sequence %" PRId64
                  " is not above the last accepted %" PRId64 " of this mission",
                  h.sequence, d->last_sequence);
  } else if (h.step >= 0 && h.step < d->last_step) {
    reject_locked(d, &c->rejected_step_backwards,
                  "health estimate rejected: step %d goes back from step %d (1-based)",
                  h.step + 1, d->last_step + 1);
  } else if (is_stale(d, h.timestamp_us, daemon_now_us(), &age_ms)) {
    reject_locked(d, &c->stale,
                  "health estimate %" PRId64 " is stale: timestamp_us is %.0f ms %s now, the "
                  "limit is %.0f ms (--max-age-ms)",
                  h.sequence, fabs(age_ms), age_ms >= 0.0 ? "before" : "after",
                  d->cfg.max_age_ms);
  } else if (rc_message_health_read(&h, &d->mission, sys, d->last_sequence, d->pending_set, why,
                                    sizeof why) != RC_OK) {
    reject_locked(d, &c->rejected_invalid, "health estimate rejected: %s", why);
  } else {
    accepted = 1;
    c->accepted++;
    if (d->last_sequence != INT64_MIN) { /* h.sequence is above it: the gap in unsigned */
      c->missing += (uint64_t)h.sequence - (uint64_t)d->last_sequence - 1u;
    }
    d->last_sequence = h.sequence;
    d->last_step = h.step;
    if (d->pending.valid) {
      c->superseded++; /* latest wins */
    }
    d->pending = (job_t){.valid = 1, .sequence = h.sequence, .step = h.step,
                         .timestamp_us = h.timestamp_us, .received_s = received_s,
                         .generation = d->generation};
    snprintf(d->pending.mission_id, sizeof d->pending.mission_id, "%s", d->mission.id);
    pthread_cond_signal(&d->wake);
  }
  pthread_mutex_unlock(&d->lock);
  reconf_health_estimate_t_decode_cleanup(&h);
  if (!accepted) {
    quick_status(d);
  } else if (!d->cfg.background) {
    process_one(d);
  }
}

static void on_mission(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  (void)channel;
  daemon_t *d = user;
  reconf_mission_t m;
  char why[200];
  const rc_status_t dst = rc_message_mission_decode(rbuf->data, rbuf->data_size, &m, why,
                                                    sizeof why);
  pthread_mutex_lock(&d->lock);
  daemon_counts_t *c = &d->counts;
  c->missions_received++;
  int accepted = 0;
  if (dst != RC_OK) {
    reject_locked(d, &c->rejected_malformed, "mission refused before decoding: %s", why);
  } else if (d->pinned_id[0] && strcmp(m.mission_id, d->pinned_id) != 0) {
    reject_locked(d, &c->rejected_mission_unauthorized,
                  "mission '%.63s' refused: this daemon takes only mission '%s' (--mission-id)",
                  m.mission_id, d->pinned_id);
  } else {
    /* A mission starting at step 0 is a new session unless it is the known
     * one again (same id and time stamp: a client re-sending it), which
     * replaces the profile like an update. */
    const int same_id = d->mission.known && strcmp(m.mission_id, d->mission.id) == 0;
    const int resend = same_id && m.timestamp_us == d->session;
    const int fresh = m.first_step == 0 && !resend;
    rc_mission_state_t next;
    if (fresh) {
      memset(&next, 0, sizeof next);
    } else {
      next = d->mission;
    }
    if (rc_message_mission_apply_form(&next, &m, d->scenario.mission_form, &d->scenario.vessel,
                                      &d->scenario.system, why,
                                 sizeof why) != RC_OK) {
      reject_locked(d, &c->rejected_mission_invalid, "mission rejected: %s", why);
    } else {
      accepted = 1;
      c->accepted++;
      d->mission = next;
      if (fresh) { /* a new mission: its estimates count from scratch */
        d->session = m.timestamp_us;
        d->generation++;
        d->restored = 0;
        d->last_sequence = INT64_MIN;
        d->last_step = -1;
        d->previous = rc_system_standard(&d->scenario.system);
        rc_history_start(&d->history, d->previous);
        d->decided_step = -1;
        d->session_distance_m =
            rc_advice_distance_m(&next.mission, 0, RC_ADVICE_DEFAULT_STEP_S);
        /* every mission plans from the stream of --seed: the same mission
         * sent again gets the same decisions */
        rc_rng_seed(&d->rng, d->cfg.seed);
        d->step_rng = d->rng;
        if (d->pending.valid) { /* an estimate of the old mission */
          d->pending.valid = 0;
          c->superseded++;
        }
      }
    }
  }
  pthread_mutex_unlock(&d->lock);
  if (dst == RC_OK) {
    reconf_mission_t_decode_cleanup(&m);
  }
  if (accepted) {
    save_state(d);
  }
  quick_status(d); /* says at once whether it was taken */
}

/* ---- life cycle ---------------------------------------------------------- */

/* Write every page of `mem` (volatile: a compiler may turn malloc and a
 * memset to zero into calloc, which touches nothing), so the memory is
 * resident from here on and a cap fails now, not mid-plan. */
static void commit(void *mem, size_t bytes) {
  volatile unsigned char *p = mem;
  const long page = sysconf(_SC_PAGESIZE);
  const size_t step = page > 0 ? (size_t)page : 4096;
  for (size_t i = 0; i < bytes; i += step) {
    p[i] = 0;
  }
  if (bytes > 0) {
    p[bytes - 1] = 0;
  }
}

double daemon_min_memory_mib(const daemon_config_t *cfg, const rc_scenario_t *scenario) {
  rc_planner_config_t pc;
  rc_planner_config_default(&pc, cfg->particles);
  pc.iterations = cfg->iterations;
  pc.deadline_ms = cfg->deadline_ms;
  pc.explain = 1; /* every decision carries the root's alternatives */
  rc_powerchain_t *tree = rc_powerchain_create(&scenario->system, cfg->particles);
  if (tree == NULL) {
    return 0.0;
  }
  const rc_model_t model = rc_powerchain_model(tree);
  const size_t need = rc_planner_min_bytes(&pc, &model);
  rc_powerchain_destroy(tree);
  /* each thread's share is rounded down to 64 bytes (parallel.c) */
  return (double)(need + 64) * (double)cfg->threads / (1024.0 * 1024.0);
}

/* Create the planner; on failure say why in `why`. The arena is touched
 * page by page, so a memory cap (MemoryMax, ulimit) fails here. */
static int open_planner(daemon_t *d, const rc_planner_config_t *pc, char *why, size_t why_size) {
  const daemon_config_t *cfg = &d->cfg;
  d->arena_bytes = (size_t)(cfg->memory_mib * 1024.0 * 1024.0);
  d->arena = malloc(d->arena_bytes);
  if (d->arena == NULL) {
    snprintf(why, why_size, "cannot reserve a %.1f MiB planner arena", cfg->memory_mib);
    return -1;
  }
  commit(d->arena, d->arena_bytes);
  rc_status_t st = RC_OK;
  d->planner = rc_parallel_create(pc, cfg->threads, &d->scenario.system, RC_INTEGRATOR_CVODE, 4,
                                  d->arena, d->arena_bytes, &st);
  if (d->planner != NULL) {
    return 0;
  }
  /* Say how much a thread would need (the tree's model of this system). */
  size_t need = 0;
  rc_powerchain_t *pc_tree = rc_powerchain_create(&d->scenario.system, cfg->particles);
  if (pc_tree != NULL) {
    const rc_model_t model = rc_powerchain_model(pc_tree);
    need = rc_planner_min_bytes(pc, &model);
    rc_powerchain_destroy(pc_tree);
  }
  snprintf(why, why_size,
           "cannot set up the planner: --memory-mib %g with %u thread%s: %s (each thread needs "
           "at least %zu bytes)",
           cfg->memory_mib, cfg->threads, cfg->threads == 1 ? "" : "s", rc_strerror(st), need);
  return -1;
}

/* The advisor, when advice is on (cfg.min_success > 0). */
static int open_advisor(daemon_t *d, char *why, size_t why_size) {
  if (!(d->cfg.min_success > 0.0)) {
    return 0;
  }
  rc_advice_config_t ac;
  rc_advice_config_default(&ac);
  ac.min_success = d->cfg.min_success;
  ac.max_added_steps = d->cfg.max_added_steps;
  ac.max_loss_m = d->cfg.loss_fraction ? 0.0 : d->cfg.loss_value;
  ac.form = d->scenario.mission_form;
  const char *problem = NULL;
  rc_status_t st = RC_E_INVALID_ARG;
  if (!(d->cfg.loss_fraction ? d->cfg.loss_value <= 1.0 : 1) ||
      rc_advice_config_check(&ac, &problem) != RC_OK ||
      (d->advisor = rc_advisor_create(&ac, &d->scenario.system, &d->scenario.vessel,
                                      d->cfg.particles, &st)) == NULL) {
    snprintf(why, why_size, "mission advice: %s",
             problem ? problem : d->cfg.loss_fraction ? "a fraction must be 0..1" : rc_strerror(st));
    return -1;
  }
  return 0;
}

static int64_t make_instance(void) {
  uint64_t x = (uint64_t)daemon_now_us() ^ ((uint64_t)getpid() << 40);
  int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    uint64_t r = 0;
    if (read(fd, &r, sizeof r) == (ssize_t)sizeof r) {
      x ^= r;
    }
    close(fd);
  }
  return (int64_t)(x & INT64_MAX);
}

daemon_t *daemon_open(lcm_t *lcm, const daemon_config_t *cfg, const rc_scenario_t *scenario,
                      char *why, size_t why_size) {
  daemon_t *d = calloc(1, sizeof *d);
  if (d == NULL || lcm == NULL || cfg == NULL || scenario == NULL) {
    snprintf(why, why_size, d == NULL ? "out of memory" : "no LCM instance, settings or scenario");
    free(d);
    return NULL;
  }
  pthread_mutex_init(&d->lock, NULL);
  pthread_mutex_init(&d->publish_lock, NULL);
  pthread_mutex_init(&d->state_lock, NULL);
  pthread_cond_init(&d->wake, NULL);
  pthread_cond_init(&d->idle, NULL);
  atomic_init(&d->cancel, 0);
  atomic_init(&d->beat_stop, 0);
  atomic_init(&d->loop_alive_s, mono_s());
  d->cfg = *cfg;
  d->lcm = lcm;
  d->scenario = *scenario;
  d->instance = make_instance();
  const rc_system_t *sys = &d->scenario.system;
  d->fingerprint = rc_system_fingerprint(sys);
  d->last_sequence = INT64_MIN;
  d->last_step = -1;
  d->previous = rc_system_standard(sys);
  d->step_previous = d->previous;
  rc_constraints_from_system(&d->cons, sys);
  rc_history_start(&d->history, d->previous);
  d->step_history = d->history;
  d->decided_step = -1;
  rc_rng_seed(&d->rng, cfg->seed);
  d->step_rng = d->rng;
  if (cfg->mission_id != NULL) {
    if (cfg->mission_id[0] == '\0' || strlen(cfg->mission_id) >= sizeof d->pinned_id) {
      snprintf(why, why_size, "--mission-id must be 1..%d bytes", RC_MISSION_ID_MAX - 1);
      daemon_close(d);
      return NULL;
    }
    snprintf(d->pinned_id, sizeof d->pinned_id, "%s", cfg->mission_id);
  }
  d->cfg.mission_id = NULL;
  if (cfg->state_dir != NULL) {
    struct stat st;
    if (cfg->state_dir[0] == '\0' || strlen(cfg->state_dir) >= sizeof d->state_dir) {
      snprintf(why, why_size, "--state-dir must be 1..%d bytes", PATH_BYTES - 1);
      daemon_close(d);
      return NULL;
    }
    if (stat(cfg->state_dir, &st) != 0 || !S_ISDIR(st.st_mode) ||
        access(cfg->state_dir, W_OK | X_OK) != 0) {
      snprintf(why, why_size, "--state-dir %s: %s", cfg->state_dir,
               errno && !(stat(cfg->state_dir, &st) == 0 && !S_ISDIR(st.st_mode))
                   ? strerror(errno)
                   : "not a writable directory");
      daemon_close(d);
      return NULL;
    }
    snprintf(d->state_dir, sizeof d->state_dir, "%s", cfg->state_dir);
    state_restore(d);
  }
  d->cfg.state_dir = NULL;
  const size_t received_bytes = rc_particles_bytes(sys, cfg->max_particles);
  const size_t root_bytes = rc_particles_bytes(sys, cfg->particles);
  d->set_mem[0] = malloc(received_bytes);
  d->set_mem[1] = malloc(received_bytes);
  d->root_mem = malloc(root_bytes);
  if (d->set_mem[0] && d->set_mem[1]) { /* committed, like the arena */
    commit(d->set_mem[0], received_bytes);
    commit(d->set_mem[1], received_bytes);
  }
  if (!d->set_mem[0] || !d->set_mem[1] || !d->root_mem ||
      rc_particles_init(&d->sets[0], sys, cfg->max_particles, d->set_mem[0], received_bytes) !=
          RC_OK ||
      rc_particles_init(&d->sets[1], sys, cfg->max_particles, d->set_mem[1], received_bytes) !=
          RC_OK ||
      rc_particles_init(&d->root, sys, cfg->particles, d->root_mem, root_bytes) != RC_OK) {
    snprintf(why, why_size, "cannot reserve memory for %zu particles", cfg->max_particles);
    daemon_close(d);
    return NULL;
  }
  d->pending_set = &d->sets[0];
  d->work_set = &d->sets[1];
  rc_planner_config_t pc;
  rc_planner_config_default(&pc, cfg->particles);
  pc.iterations = cfg->iterations;
  pc.deadline_ms = cfg->deadline_ms;
  pc.objective = (rc_objective_t)cfg->objective;
  pc.improve_kicks = cfg->improve_kicks;
  pc.stall_iterations = cfg->stall_iterations;
  pc.explain = 1; /* every decision carries the root's alternatives */
  pc.cancel = cancel_flag(d);
  const char *problem = NULL;
  if (rc_planner_config_check(&pc, &problem) != RC_OK) {
    snprintf(why, why_size, "planner settings: %s", problem);
    daemon_close(d);
    return NULL;
  }
  if (open_planner(d, &pc, why, why_size) != 0 || open_advisor(d, why, why_size) != 0) {
    daemon_close(d);
    return NULL;
  }
  d->health_sub = lcm_subscribe(lcm, cfg->health_channel, on_health, d);
  d->mission_sub = lcm_subscribe(lcm, cfg->mission_channel, on_mission, d);
  if (d->health_sub == NULL || d->mission_sub == NULL) {
    snprintf(why, why_size, "cannot subscribe to %s and %s", cfg->health_channel,
             cfg->mission_channel);
    daemon_close(d);
    return NULL;
  }
  /* LCM drops what does not fit a subscription's queue, uncounted; the
   * handlers are short, so a deep queue holds any burst they fall behind. */
  lcm_subscription_set_queue_capacity(d->health_sub, 4096);
  lcm_subscription_set_queue_capacity(d->mission_sub, 256);
  if (cfg->background) {
    if (pthread_create(&d->planner_thread, NULL, planner_main, d) != 0) {
      snprintf(why, why_size, "cannot start the planner thread");
      daemon_close(d);
      return NULL;
    }
    d->planner_started = 1;
    if (pthread_create(&d->beat_thread, NULL, beat_main, d) != 0) {
      snprintf(why, why_size, "cannot start the heartbeat thread");
      daemon_close(d);
      return NULL;
    }
    d->beat_started = 1;
  }
  return d;
}

void daemon_stop(daemon_t *d) {
  if (d->planner_started) {
    if (d->cfg.stop == NULL) {
      atomic_store(&d->cancel, 1); /* a running plan ends within an iteration */
    }
    pthread_mutex_lock(&d->lock);
    d->stopping = 1;
    pthread_cond_broadcast(&d->wake);
    pthread_mutex_unlock(&d->lock);
    pthread_join(d->planner_thread, NULL);
    d->planner_started = 0;
  }
  if (d->beat_started) {
    atomic_store(&d->beat_stop, 1);
    pthread_join(d->beat_thread, NULL);
    d->beat_started = 0;
  }
}

void daemon_close(daemon_t *d) {
  if (d == NULL) {
    return;
  }
  daemon_stop(d);
  if (d->health_sub) {
    lcm_unsubscribe(d->lcm, d->health_sub);
  }
  if (d->mission_sub) {
    lcm_unsubscribe(d->lcm, d->mission_sub);
  }
  rc_parallel_destroy(d->planner);
  rc_advisor_destroy(d->advisor);
  free(d->arena);
  free(d->set_mem[0]);
  free(d->set_mem[1]);
  free(d->root_mem);
  pthread_cond_destroy(&d->wake);
  pthread_cond_destroy(&d->idle);
  pthread_mutex_destroy(&d->state_lock);
  pthread_mutex_destroy(&d->publish_lock);
  pthread_mutex_destroy(&d->lock);
  free(d);
}

void daemon_counts(daemon_t *d, daemon_counts_t *out) {
  pthread_mutex_lock(&d->lock);
  *out = d->counts;
  out->queued = d->pending.valid;
  out->planning = d->busy;
  pthread_mutex_unlock(&d->lock);
}
