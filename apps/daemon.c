#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include "daemon.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "app_common.h"
#include "reconf/messages.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

struct daemon {
  daemon_config_t cfg;
  lcm_t *lcm;
  rc_scenario_t scenario;
  rc_rng_t rng;
  rc_mission_state_t mission;
  int64_t last_sequence;
  rc_configuration_t previous;
  void *received_mem;
  void *root_mem;
  rc_particles_t received; /* the estimate as sent (max_particles) */
  rc_particles_t root;     /* what the planner plans from (particles) */
  rc_propulsion_t *tree;
  app_planner_t planner;
  rc_decision_storage_t decision_storage;
  daemon_counts_t counts;
  lcm_subscription_t *health_sub;
  lcm_subscription_t *mission_sub;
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
      .deadline_ms = 0.0,
      .memory_mib = 64.0,
      .seed = 1,
      .threads = 1,
  };
}

int64_t daemon_now_us(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static void reject(daemon_t *d, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(d->counts.last_error, sizeof d->counts.last_error, fmt, ap);
  va_end(ap);
  d->counts.rejected++;
  daemon_heartbeat(d); /* says at once why */
}

/* Read the particle count of an encoded health estimate without decoding
 * it, so that a hostile count is refused before lcm-gen allocates for it.
 * Layout: fingerprint, timestamp, sequence (8 bytes each), the mission id
 * (int32 length with its NUL, then the bytes), step, particle_count. */
static int peek_particle_count(const unsigned char *buf, size_t size, int64_t *count) {
  size_t at = 24;
  if (size < at + 4) {
    return -1;
  }
  uint32_t len = (uint32_t)buf[at] << 24 | (uint32_t)buf[at + 1] << 16 |
                 (uint32_t)buf[at + 2] << 8 | buf[at + 3];
  at += 4;
  if (len > size || size - at < (size_t)len + 8) {
    return -1;
  }
  at += len + 4; /* the string, then step */
  int32_t n = (int32_t)((uint32_t)buf[at] << 24 | (uint32_t)buf[at + 1] << 16 |
                        (uint32_t)buf[at + 2] << 8 | buf[at + 3]);
  *count = n;
  return 0;
}

static void publish_decision(daemon_t *d, const rc_plan_t *plan, const reconf_health_estimate_t *h,
                             int32_t code, const char *text) {
  reconf_decision_t msg;
  rc_message_decision_fill(&msg, &d->decision_storage, plan, rc_configuration_standard(),
                           d->mission.id, h->step, h->sequence, daemon_now_us(), code, text);
  if (reconf_decision_t_publish(d->lcm, d->cfg.decision_channel, &msg) != 0) {
    snprintf(d->counts.last_error, sizeof d->counts.last_error, "publishing a decision failed");
  }
  d->previous = plan ? plan->chosen : rc_configuration_standard();
  d->counts.decisions++;
}

/* Plan from an accepted estimate; a failed plan still answers, with the
 * standard configuration flagged in the status. */
static void plan_and_answer(daemon_t *d, const reconf_health_estimate_t *h) {
  rc_status_t st = RC_OK;
  const rc_particles_t *root = &d->received;
  int uniform = 1;
  for (size_t i = 1; i < d->received.count; i++) {
    uniform = uniform && d->received.weight[i] == d->received.weight[0];
  }
  if (d->received.count != d->cfg.particles || !uniform) {
    st = rc_particles_resample(&d->root, &d->received, d->cfg.particles, &d->rng, NULL);
    root = &d->root;
  }
  if (st == RC_OK) {
    st = app_planner_plan(&d->planner, root, &d->mission.mission, (size_t)h->step,
                          d->previous, &d->rng);
  }
  if (st == RC_OK) {
    publish_decision(d, d->planner.plan, h, 0, "planned");
    return;
  }
  char text[200];
  snprintf(text, sizeof text, "fallback to (E12, M12): planning failed: %s", rc_strerror(st));
  snprintf(d->counts.last_error, sizeof d->counts.last_error, "%s", text);
  d->counts.fallbacks++;
  publish_decision(d, NULL, h, st == RC_E_DEADLINE ? 2 : 1, text);
}

static void on_health(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  (void)channel;
  daemon_t *d = user;
  int64_t count = 0;
  if (peek_particle_count(rbuf->data, rbuf->data_size, &count) != 0 || count < 1 ||
      count > (int64_t)d->cfg.max_particles) {
    reject(d, "health estimate refused before decoding: particle_count %lld outside 1..%zu "
              "or message truncated",
           (long long)count, d->cfg.max_particles);
    return;
  }
  reconf_health_estimate_t h;
  memset(&h, 0, sizeof h);
  if (reconf_health_estimate_t_decode(rbuf->data, 0, (int)rbuf->data_size, &h) < 0) {
    reconf_health_estimate_t_decode_cleanup(&h); /* frees what a failed decode left */
    reject(d, "health estimate: cannot decode (wrong type, size or fingerprint)");
    return;
  }
  char why[200];
  rc_status_t st =
      rc_message_health_read(&h, &d->mission, d->last_sequence, &d->received, why, sizeof why);
  if (st != RC_OK) {
    reject(d, "health estimate rejected: %s", why);
  } else {
    d->counts.accepted++;
    d->last_sequence = h.sequence;
    plan_and_answer(d, &h);
  }
  reconf_health_estimate_t_decode_cleanup(&h);
}

static void on_mission(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  (void)channel;
  daemon_t *d = user;
  reconf_mission_t m;
  memset(&m, 0, sizeof m);
  if (reconf_mission_t_decode(rbuf->data, 0, (int)rbuf->data_size, &m) < 0) {
    reconf_mission_t_decode_cleanup(&m);
    reject(d, "mission: cannot decode (wrong type, size or fingerprint)");
    return;
  }
  char why[200];
  const int same = d->mission.known && m.mission_id && strcmp(m.mission_id, d->mission.id) == 0;
  rc_status_t st = rc_message_mission_apply(&d->mission, &m, &d->scenario.vessel,
                                            &d->scenario.propulsion, why, sizeof why);
  if (st != RC_OK) {
    reject(d, "mission rejected: %s", why);
  } else {
    d->counts.accepted++;
    if (!same) { /* a new mission: its estimates count from scratch */
      d->last_sequence = INT64_MIN;
      d->previous = rc_configuration_standard();
    }
  }
  reconf_mission_t_decode_cleanup(&m);
}

daemon_t *daemon_open(lcm_t *lcm, const daemon_config_t *cfg, const rc_scenario_t *scenario,
                      char *why, size_t why_size) {
  daemon_t *d = calloc(1, sizeof *d);
  if (d == NULL || lcm == NULL) {
    snprintf(why, why_size, "out of memory");
    free(d);
    return NULL;
  }
  d->cfg = *cfg;
  d->lcm = lcm;
  d->scenario = *scenario;
  d->last_sequence = INT64_MIN;
  d->previous = rc_configuration_standard();
  rc_rng_seed(&d->rng, cfg->seed);
  d->received_mem = malloc(rc_particles_bytes(cfg->max_particles));
  d->root_mem = malloc(rc_particles_bytes(cfg->particles));
  d->tree = rc_propulsion_create(&scenario->propulsion, cfg->particles);
  if (!d->received_mem || !d->root_mem || !d->tree ||
      rc_particles_init(&d->received, cfg->max_particles, d->received_mem,
                        rc_particles_bytes(cfg->max_particles)) != RC_OK ||
      rc_particles_init(&d->root, cfg->particles, d->root_mem,
                        rc_particles_bytes(cfg->particles)) != RC_OK) {
    snprintf(why, why_size, "cannot reserve memory for %zu particles", cfg->max_particles);
    daemon_close(d);
    return NULL;
  }
  rc_planner_config_t pc;
  rc_planner_config_default(&pc, cfg->particles);
  pc.iterations = cfg->iterations;
  pc.deadline_ms = cfg->deadline_ms;
  const char *problem = NULL;
  if (rc_planner_config_check(&pc, &problem) != RC_OK) {
    snprintf(why, why_size, "planner settings: %s", problem);
    daemon_close(d);
    return NULL;
  }
  if (app_planner_open(&d->planner, "reconfd", scenario, &pc, RC_INTEGRATOR_CVODE, 4,
                       cfg->memory_mib, cfg->threads) != 0) {
    snprintf(why, why_size, "cannot set up the planner (see above)");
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
  return d;
}

void daemon_close(daemon_t *d) {
  if (d == NULL) {
    return;
  }
  if (d->health_sub) {
    lcm_unsubscribe(d->lcm, d->health_sub);
  }
  if (d->mission_sub) {
    lcm_unsubscribe(d->lcm, d->mission_sub);
  }
  app_planner_close(&d->planner);
  rc_propulsion_destroy(d->tree);
  free(d->received_mem);
  free(d->root_mem);
  free(d);
}

void daemon_heartbeat(daemon_t *d) {
  reconf_status_t s = {
      .timestamp_us = daemon_now_us(),
      .alive = 1,
      .accepted = (int64_t)d->counts.accepted,
      .rejected = (int64_t)d->counts.rejected,
      .last_error = d->counts.last_error,
  };
  reconf_status_t_publish(d->lcm, d->cfg.status_channel, &s);
}

void daemon_counts(const daemon_t *d, daemon_counts_t *out) { *out = d->counts; }
