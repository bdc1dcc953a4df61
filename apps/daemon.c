#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include "daemon.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "reconf/messages.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

struct daemon {
  daemon_config_t cfg;
  lcm_t *lcm;
  rc_scenario_t scenario; /* its system is the one planned for */
  rc_rng_t rng;
  rc_mission_state_t mission;
  int64_t last_sequence;
  int previous; /* configuration applied in the step before; -1 for none */
  void *received_mem;
  void *root_mem;
  rc_particles_t received; /* the estimate as sent (max_particles) */
  rc_particles_t root;     /* what the planner plans from (particles) */
  void *arena;
  size_t arena_bytes;
  rc_parallel_t *planner;
  rc_plan_t plan;
  rc_decision_storage_t decision_storage;
  char text[RC_CONFIGURATION_NAME_MAX + 200];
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

static void publish_decision(daemon_t *d, const rc_plan_t *plan, int fallback,
                             const reconf_health_estimate_t *h, int32_t code, const char *text) {
  reconf_decision_t msg;
  rc_message_decision_fill(&msg, &d->decision_storage, &d->scenario.system, plan, fallback,
                           d->mission.id, h->step, h->sequence, daemon_now_us(), code, text);
  if (reconf_decision_t_publish(d->lcm, d->cfg.decision_channel, &msg) != 0) {
    snprintf(d->counts.last_error, sizeof d->counts.last_error, "publishing a decision failed");
  }
  d->previous = plan ? plan->chosen : fallback;
  d->counts.decisions++;
}

/* Plan from an accepted estimate; a failed plan still answers, with the
 * system's fallback for the step (rc_system_fallback) flagged in the
 * status. */
static void plan_and_answer(daemon_t *d, const reconf_health_estimate_t *h) {
  const rc_system_t *sys = &d->scenario.system;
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
    st = rc_parallel_plan(d->planner, root, &d->mission.mission, (size_t)h->step, d->previous,
                          &d->rng, &d->plan);
  }
  if (st == RC_OK) {
    publish_decision(d, &d->plan, -1, h, 0, "planned");
    return;
  }
  const int fallback = rc_system_fallback(sys, (size_t)h->step);
  char name[RC_CONFIGURATION_NAME_MAX] = "none";
  if (fallback >= 0) {
    rc_system_configuration_name(sys, (size_t)fallback, name, sizeof name);
  }
  snprintf(d->text, sizeof d->text, "fallback to %s: planning failed: %s", name,
           rc_strerror(st));
  /* the status carries what fits */
  const size_t len = strnlen(d->text, sizeof d->counts.last_error - 1);
  memcpy(d->counts.last_error, d->text, len);
  d->counts.last_error[len] = '\0';
  d->counts.fallbacks++;
  publish_decision(d, NULL, fallback, h, st == RC_E_DEADLINE ? 2 : 1, d->text);
}

static void on_health(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  (void)channel;
  daemon_t *d = user;
  char why[224];
  reconf_health_estimate_t h;
  /* The structure (type, lengths, counts) is checked on the raw bytes, so a
   * hostile count never reaches lcm-gen's allocator. */
  if (rc_message_health_decode(rbuf->data, rbuf->data_size, d->cfg.max_particles, &h, why,
                               sizeof why) != RC_OK) {
    reject(d, "health estimate refused before decoding: %s", why);
    return;
  }
  rc_status_t st = rc_message_health_read(&h, &d->mission, &d->scenario.system, d->last_sequence,
                                          &d->received, why, sizeof why);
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
                                            &d->scenario.system, why, sizeof why);
  if (st != RC_OK) {
    reject(d, "mission rejected: %s", why);
  } else {
    d->counts.accepted++;
    if (!same) { /* a new mission: its estimates count from scratch */
      d->last_sequence = INT64_MIN;
      d->previous = rc_system_standard(&d->scenario.system);
    }
  }
  reconf_mission_t_decode_cleanup(&m);
}

/* Create the planner; on failure say why in `why`. */
static int open_planner(daemon_t *d, const rc_planner_config_t *pc, char *why, size_t why_size) {
  const daemon_config_t *cfg = &d->cfg;
  d->arena_bytes = (size_t)(cfg->memory_mib * 1024.0 * 1024.0);
  d->arena = malloc(d->arena_bytes);
  if (d->arena == NULL) {
    snprintf(why, why_size, "cannot reserve a %.1f MiB planner arena", cfg->memory_mib);
    return -1;
  }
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

daemon_t *daemon_open(lcm_t *lcm, const daemon_config_t *cfg, const rc_scenario_t *scenario,
                      char *why, size_t why_size) {
  daemon_t *d = calloc(1, sizeof *d);
  if (d == NULL || lcm == NULL || cfg == NULL || scenario == NULL) {
    snprintf(why, why_size, d == NULL ? "out of memory" : "no LCM instance, settings or scenario");
    free(d);
    return NULL;
  }
  d->cfg = *cfg;
  d->lcm = lcm;
  d->scenario = *scenario;
  const rc_system_t *sys = &d->scenario.system;
  d->last_sequence = INT64_MIN;
  d->previous = rc_system_standard(sys);
  rc_rng_seed(&d->rng, cfg->seed);
  const size_t received_bytes = rc_particles_bytes(sys, cfg->max_particles);
  const size_t root_bytes = rc_particles_bytes(sys, cfg->particles);
  d->received_mem = malloc(received_bytes);
  d->root_mem = malloc(root_bytes);
  if (!d->received_mem || !d->root_mem ||
      rc_particles_init(&d->received, sys, cfg->max_particles, d->received_mem,
                        received_bytes) != RC_OK ||
      rc_particles_init(&d->root, sys, cfg->particles, d->root_mem, root_bytes) != RC_OK) {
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
  if (open_planner(d, &pc, why, why_size) != 0) {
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
  rc_parallel_destroy(d->planner);
  free(d->arena);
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
