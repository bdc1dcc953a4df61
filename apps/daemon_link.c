#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include "daemon_link.h"

#include "app_common.h"

#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/lcm.h>

#include "daemon.h"
#include "reconf/messages.h"
#include "reconf_advice_t.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

struct daemon_link {
  rc_system_t system;
  lcm_t *lcm;
  daemon_config_t channels; /* the daemon's default channel names */
  double timeout_ms;
  int64_t sequence;
  /* the mission as last sent (re-sent when the daemon lacks it) */
  char mission_id[RC_MISSION_ID_MAX];
  int64_t session; /* timestamp_us of the mission message that started it */
  size_t total_steps;
  double speed_mps[RC_MAX_STEPS];
  double speed_sd_mps[RC_MAX_STEPS];
  int uncertain; /* some standard deviation is not 0: they are sent */
  size_t sea_states;
  double sea_weight[RC_MAX_SEA_STATES], sea_factor[RC_MAX_SEA_STATES];
  int mission_sent;
  /* the last status seen */
  int statuses;
  int64_t instance;
  int restarted;      /* a status from another instance came */
  int lacks_mission;  /* the last status says the daemon lacks our mission */
  int64_t accepted;
  int64_t rejected;
  char last_error[200];
  /* the last decision: its identity, and its verdict, made while its arrays
   * were alive */
  char answered_mission[RC_MISSION_ID_MAX];
  int64_t answered_sequence;
  int64_t decision_step;
  int decision_ok;
  int decision_configuration;
  int decision_status;
  char decision_why[256];
  int64_t ignored_decisions; /* for another mission, step or sequence */
  lcm_subscription_t *decision_sub;
  lcm_subscription_t *status_sub;
  /* mission advice (docs/advice.md): the last one read, and the daemon's
   * last reported planning flag */
  int planning;
  double heard_busy_s; /* when a status last said reconfd plans or has an estimate queued */
  int advice_ok;             /* 1: `advice` holds a checked advice */
  int64_t advice_sequence;   /* the estimate its decision answered */
  char advice_mission[RC_MISSION_ID_MAX];
  rc_advice_t advice;
  lcm_subscription_t *advice_sub;
};

/* Decisions and statuses pass the bounded decoders (reconf/messages.h)
 * before anything of them is used. */
static void on_decision(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  (void)channel;
  daemon_link_t *link = user;
  reconf_decision_t msg;
  char why[200];
  if (rc_message_decision_decode(rbuf->data, rbuf->data_size, &msg, why, sizeof why) != RC_OK) {
    link->ignored_decisions++;
    return;
  }
  /* The message's arrays and strings live only during the handler: check
   * it now (rc_message_decision_read) for the step it says it answers. */
  snprintf(link->answered_mission, sizeof link->answered_mission, "%s", msg.mission_id);
  link->decision_step = msg.step;
  link->decision_status = msg.status_code;
  link->decision_ok = msg.step >= 0 &&
                      rc_message_decision_read(&msg, &link->system, (size_t)msg.step,
                                               &link->decision_configuration,
                                               link->decision_why,
                                               sizeof link->decision_why) == RC_OK;
  if (msg.step < 0) {
    snprintf(link->decision_why, sizeof link->decision_why, "step %d", msg.step);
  }
  link->answered_sequence = msg.health_sequence;
  reconf_decision_t_decode_cleanup(&msg);
}

/* An advice: checked (rc_message_advice_read against the mission as sent)
 * and kept with what a caller prints and applies. */
static void on_advice(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  (void)channel;
  daemon_link_t *link = user;
  reconf_advice_t msg;
  char why[200];
  if (rc_message_advice_decode(rbuf->data, rbuf->data_size, &msg, why, sizeof why) != RC_OK) {
    return;
  }
  rc_advice_t *a = &link->advice;
  size_t steps = 0;
  link->advice_ok = msg.step >= 0 && msg.step < RC_MAX_STEPS &&
                    rc_message_advice_read(&msg, &link->system, (size_t)msg.step, link->speed_mps,
                                           a->speed_mps, &steps, why, sizeof why) == RC_OK;
  if (link->advice_ok) {
    snprintf(link->advice_mission, sizeof link->advice_mission, "%s", msg.mission_id);
    link->advice_sequence = msg.health_sequence;
    a->sought = 1;
    a->reached = msg.reached;
    a->step = (size_t)msg.step;
    a->steps = steps;
    a->success_before = msg.success_before;
    a->success = msg.success;
    a->lowered_m = msg.lowered_m;
    a->given_up_m = msg.given_up_m;
    a->added_steps = (unsigned)msg.added_steps;
    a->changed_steps = (unsigned)msg.changed_steps;
    a->seconds = msg.advice_s;
    a->plan.steps = (size_t)msg.speed_count;
    for (int k = 0; k < msg.speed_count; k++) {
      a->plan.plan[k] = msg.plan_configuration[k];
    }
    a->plan.chosen = a->plan.plan[0];
  }
  reconf_advice_t_decode_cleanup(&msg);
}

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  (void)channel;
  daemon_link_t *link = user;
  reconf_status_t msg;
  char why[200];
  if (rc_message_status_decode(rbuf->data, rbuf->data_size, &msg, why, sizeof why) != RC_OK) {
    return;
  }
  if (link->statuses > 0 && msg.instance != link->instance) {
    link->restarted = 1;
  }
  link->instance = msg.instance;
  link->statuses++;
  link->accepted = msg.accepted;
  link->rejected = msg.rejected;
  link->planning = msg.planning;
  if (msg.planning || msg.queued) {
    link->heard_busy_s = app_monotonic_s();
  }
  link->lacks_mission = link->mission_sent &&
                        !(msg.mission_known && strcmp(msg.mission_id, link->mission_id) == 0 &&
                          msg.mission_session == link->session);
  snprintf(link->last_error, sizeof link->last_error, "%s", msg.last_error);
  reconf_status_t_decode_cleanup(&msg);
}

/* The longest any one wait lasts, however busy reconfd says it is: a safety
 * net against a daemon that plans forever, not a budget (docs/deployment.md). */
#define LINK_MAX_WAIT_S 1800.0

/* Handle messages until done(link); 0 when done, -1 once the timeout has
 * passed since the later of `start_s` and the last status saying reconfd is
 * busy (planning, or an estimate queued): a slow machine's long plan is
 * waited for as long as its heartbeat says it is being made. */
static int wait_for(daemon_link_t *link, int (*done)(const daemon_link_t *, const void *),
                    const void *arg, double start_s) {
  const double cap = start_s + (link->timeout_ms / 1000.0 > LINK_MAX_WAIT_S
                                    ? link->timeout_ms / 1000.0
                                    : LINK_MAX_WAIT_S);
  while (!done(link, arg)) {
    const double from = link->heard_busy_s > start_s ? link->heard_busy_s : start_s;
    double end = from + link->timeout_ms / 1000.0;
    end = end < cap ? end : cap;
    const double left_ms = (end - app_monotonic_s()) * 1000.0;
    if (left_ms <= 0.0) {
      return -1;
    }
    lcm_handle_timeout(link->lcm, left_ms < 100.0 ? (int)left_ms + 1 : 100);
  }
  return 0;
}

static int has_status(const daemon_link_t *link, const void *arg) {
  (void)arg;
  return link->statuses > 0;
}

daemon_link_t *daemon_link_open(const char *url, const rc_system_t *sys, double timeout_ms,
                                char *why, size_t why_size) {
  daemon_link_t *link = calloc(1, sizeof *link);
  if (link == NULL || sys == NULL) {
    snprintf(why, why_size, link == NULL ? "out of memory" : "no system");
    free(link);
    return NULL;
  }
  link->system = *sys;
  daemon_config_default(&link->channels);
  link->timeout_ms = timeout_ms;
  link->answered_sequence = -1;
  link->lcm = lcm_create(url);
  if (link->lcm == NULL) {
    snprintf(why, why_size, "cannot open LCM at '%s'", url);
    free(link);
    return NULL;
  }
  link->decision_sub =
      lcm_subscribe(link->lcm, link->channels.decision_channel, on_decision, link);
  link->status_sub = lcm_subscribe(link->lcm, link->channels.status_channel, on_status, link);
  link->advice_sub = lcm_subscribe(link->lcm, link->channels.advice_channel, on_advice, link);
  if (wait_for(link, has_status, NULL, app_monotonic_s()) != 0) {
    snprintf(why, why_size, "no heartbeat from reconfd on %s within %.0f ms",
             link->channels.status_channel, timeout_ms);
    daemon_link_close(link);
    return NULL;
  }
  return link;
}

void daemon_link_close(daemon_link_t *link) {
  if (link == NULL) {
    return;
  }
  if (link->decision_sub) {
    lcm_unsubscribe(link->lcm, link->decision_sub);
  }
  if (link->status_sub) {
    lcm_unsubscribe(link->lcm, link->status_sub);
  }
  if (link->advice_sub) {
    lcm_unsubscribe(link->lcm, link->advice_sub);
  }
  lcm_destroy(link->lcm);
  free(link);
}

static int counted(const daemon_link_t *link, const void *arg) {
  const int64_t *before = arg;
  return link->accepted > before[0] || link->rejected > before[1];
}

static int counted_or_restart(const daemon_link_t *link, const void *arg) {
  return link->restarted || counted(link, arg);
}

/* Publish the mission as known to the link from first_step on. */
static int publish_mission(daemon_link_t *link, size_t first_step) {
  reconf_mission_t m = {
      .timestamp_us = link->session,
      .mission_id = link->mission_id,
      .total_steps = (int32_t)link->total_steps,
      .first_step = (int32_t)first_step,
      .speed_count = (int32_t)(link->total_steps - first_step),
      .speed_mps = link->speed_mps + first_step,
      .speed_sd_count = link->uncertain ? (int32_t)(link->total_steps - first_step) : 0,
      .speed_sd_mps = link->speed_sd_mps + first_step,
      .sea_state_count = (int32_t)link->sea_states,
      .sea_state_weight = link->sea_weight,
      .sea_state_speed_factor = link->sea_factor,
  };
  return reconf_mission_t_publish(link->lcm, link->channels.mission_channel, &m);
}

void daemon_link_set_speed_sd(daemon_link_t *link, const double *sd_mps, size_t steps) {
  assert(link != NULL && sd_mps != NULL && steps <= RC_MAX_STEPS);
  link->uncertain = 0;
  for (size_t t = 0; t < steps; t++) {
    link->speed_sd_mps[t] = sd_mps[t];
    link->uncertain |= sd_mps[t] > 0.0;
  }
}

void daemon_link_set_sea_states(daemon_link_t *link, const double *weights, const double *factors,
                                size_t count) {
  assert(link != NULL && count <= RC_MAX_SEA_STATES && (count == 0 || (weights && factors)));
  link->sea_states = count;
  for (size_t k = 0; k < count; k++) {
    link->sea_weight[k] = weights[k];
    link->sea_factor[k] = factors[k];
  }
}

int daemon_link_send_mission(daemon_link_t *link, const char *mission_id, const double *speed_mps,
                             size_t total_steps, size_t first_step, char *why, size_t why_size) {
  if (mission_id == NULL || strlen(mission_id) >= sizeof link->mission_id || total_steps == 0 ||
      total_steps > RC_MAX_STEPS || first_step >= total_steps) {
    snprintf(why, why_size, "bad mission (id, %zu steps, first step %zu)", total_steps,
             first_step);
    return -1;
  }
  if (first_step == 0) { /* a new mission: a new session */
    snprintf(link->mission_id, sizeof link->mission_id, "%s", mission_id);
    link->session = daemon_now_us();
    link->total_steps = total_steps;
  }
  memcpy(link->speed_mps + first_step, speed_mps + first_step,
         (total_steps - first_step) * sizeof(double));
  link->mission_sent = 1;
  const double start = app_monotonic_s();
  int64_t before[2];
  for (;;) {
    /* a daemon that restarts meanwhile gets the whole mission again */
    const size_t from = link->restarted ? 0 : first_step;
    link->restarted = 0;
    before[0] = link->accepted;
    before[1] = link->rejected;
    if (publish_mission(link, from) != 0) {
      snprintf(why, why_size, "publishing the mission failed");
      return -1;
    }
    if (wait_for(link, counted_or_restart, before, start) != 0) {
      snprintf(why, why_size, "reconfd did not acknowledge the mission within %.0f ms",
               link->timeout_ms);
      return -1;
    }
    if (!link->restarted) {
      break;
    }
  }
  if (link->rejected > before[1]) {
    snprintf(why, why_size, "reconfd rejected the mission: %s", link->last_error);
    return -1;
  }
  link->lacks_mission = 0;
  return 0;
}

typedef struct {
  const char *mission_id;
  int64_t sequence;
  int64_t step;
} wanted_t;

/* A decision for our mission, step and latest sequence; or news that the
 * daemon restarted or lacks the mission (then the estimate is re-sent). */
static int answered_or_news(const daemon_link_t *link, const void *arg) {
  const wanted_t *w = arg;
  const int answered = link->answered_sequence == w->sequence &&
                       link->decision_step == w->step &&
                       strcmp(link->answered_mission, w->mission_id) == 0;
  return answered || link->restarted || link->lacks_mission;
}

int daemon_link_decide(daemon_link_t *link, const char *mission_id, const rc_particles_t *set,
                       size_t step, int *configuration, int *status_code, double *round_trip_s,
                       char *why, size_t why_size) {
  const double start = app_monotonic_s();
  int resends = 0;
  for (;;) {
    reconf_health_estimate_t h;
    rc_status_t st = rc_message_health_fill(&h, &link->system, set, mission_id, ++link->sequence,
                                            (int32_t)step, daemon_now_us());
    if (st != RC_OK) {
      snprintf(why, why_size,
               "the estimate does not fit the system (%zu states, %zu parameters): %s",
               link->system.state_dim, link->system.param_dim, rc_strerror(st));
      return -1;
    }
    if (reconf_health_estimate_t_publish(link->lcm, link->channels.health_channel, &h) != 0) {
      snprintf(why, why_size, "publishing the estimate failed");
      return -1;
    }
    const wanted_t w = {.mission_id = mission_id, .sequence = h.sequence, .step = (int64_t)step};
    if (wait_for(link, answered_or_news, &w, start) != 0) {
      snprintf(why, why_size,
               "no decision, and no heartbeat saying reconfd plans, for %.0f ms (last daemon "
               "error: %s)",
               link->timeout_ms, link->last_error[0] ? link->last_error : "none");
      return -1;
    }
    if (link->answered_sequence == w.sequence && link->decision_step == w.step &&
        strcmp(link->answered_mission, mission_id) == 0) {
      break;
    }
    /* The daemon restarted, or lacks our mission: tell it again, then send
     * the estimate again under a new sequence. */
    if (++resends > 100) {
      snprintf(why, why_size, "reconfd keeps losing the mission (%s)", link->last_error);
      return -1;
    }
    if (link->restarted) {
      fprintf(stderr, "reconf-sim: note: step %zu: reconfd restarted; sending the estimate again\n",
              step + 1);
    }
    link->restarted = 0;
    if (link->lacks_mission && link->mission_sent) {
      fprintf(stderr, "reconf-sim: note: step %zu: reconfd lacks mission %s; sending it again\n",
              step + 1, link->mission_id);
      const int64_t before[2] = {link->accepted, link->rejected};
      link->lacks_mission = 0;
      if (publish_mission(link, 0) == 0) { /* the same session: the same time stamp */
        (void)wait_for(link, counted, before, app_monotonic_s());
      }
    }
  }
  *round_trip_s = app_monotonic_s() - start;
  *status_code = link->decision_status;
  if (!link->decision_ok) {
    snprintf(why, why_size, "bad decision: %s", link->decision_why);
    return -1;
  }
  *configuration = link->decision_configuration;
  return 0;
}

/* The advice for the last decision, or a status saying the daemon is idle
 * (it publishes an advice before it goes idle). */
static int advised_or_idle(const daemon_link_t *link, const void *arg) {
  const int *statuses_then = arg;
  const int advised = link->advice_ok && link->advice_sequence == link->answered_sequence &&
                      strcmp(link->advice_mission, link->answered_mission) == 0;
  return advised || (link->statuses > *statuses_then && !link->planning);
}

int daemon_link_advice(daemon_link_t *link, rc_advice_t *out, char *why, size_t why_size) {
  const int statuses_then = link->statuses;
  if (wait_for(link, advised_or_idle, &statuses_then, app_monotonic_s()) != 0) {
    snprintf(why, why_size, "neither an advice nor an idle status within %.0f ms",
             link->timeout_ms);
    return -1;
  }
  if (!(link->advice_ok && link->advice_sequence == link->answered_sequence &&
        strcmp(link->advice_mission, link->answered_mission) == 0)) {
    return 0;
  }
  *out = link->advice;
  link->advice_ok = 0;
  return 1;
}
