#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include "daemon_link.h"

#include "app_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/lcm.h>

#include "daemon.h"
#include "reconf/messages.h"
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
  /* the last messages seen */
  int statuses;
  int64_t accepted;
  int64_t rejected;
  char last_error[200];
  int64_t answered_sequence;
  /* the last decision's verdict, made while its arrays were alive */
  int decision_ok;
  int decision_configuration;
  int decision_status;
  int64_t decision_step;
  char decision_why[256];
  reconf_decision_t_subscription_t *decision_sub;
  reconf_status_t_subscription_t *status_sub;
};

static void on_decision(const lcm_recv_buf_t *rbuf, const char *channel,
                        const reconf_decision_t *msg, void *user) {
  (void)rbuf, (void)channel;
  daemon_link_t *link = user;
  /* The message's arrays and strings live only during the handler: check
   * it now (rc_message_decision_read) for the step it says it answers. */
  link->decision_step = msg->step;
  link->decision_status = msg->status_code;
  link->decision_ok = msg->step >= 0 &&
                      rc_message_decision_read(msg, &link->system, (size_t)msg->step,
                                               &link->decision_configuration,
                                               link->decision_why,
                                               sizeof link->decision_why) == RC_OK;
  if (msg->step < 0) {
    snprintf(link->decision_why, sizeof link->decision_why, "step %d", msg->step);
  }
  link->answered_sequence = msg->health_sequence;
}

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel, const reconf_status_t *msg,
                      void *user) {
  (void)rbuf, (void)channel;
  daemon_link_t *link = user;
  link->statuses++;
  link->accepted = msg->accepted;
  link->rejected = msg->rejected;
  snprintf(link->last_error, sizeof link->last_error, "%s", msg->last_error);
}

/* Handle messages until done(link) or the timeout; 0 when done. */
static int wait_for(daemon_link_t *link, int (*done)(const daemon_link_t *, const void *),
                    const void *arg) {
  const double end = app_monotonic_s() + link->timeout_ms / 1000.0;
  while (!done(link, arg)) {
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
  link->decision_sub = reconf_decision_t_subscribe(link->lcm, link->channels.decision_channel,
                                                   on_decision, link);
  link->status_sub =
      reconf_status_t_subscribe(link->lcm, link->channels.status_channel, on_status, link);
  if (wait_for(link, has_status, NULL) != 0) {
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
    reconf_decision_t_unsubscribe(link->lcm, link->decision_sub);
  }
  if (link->status_sub) {
    reconf_status_t_unsubscribe(link->lcm, link->status_sub);
  }
  lcm_destroy(link->lcm);
  free(link);
}

static int counted(const daemon_link_t *link, const void *arg) {
  const int64_t *before = arg;
  return link->accepted > before[0] || link->rejected > before[1];
}

int daemon_link_send_mission(daemon_link_t *link, const char *mission_id, const double *speed_mps,
                             size_t total_steps, size_t first_step, char *why, size_t why_size) {
  reconf_mission_t m = {
      .timestamp_us = daemon_now_us(),
      .mission_id = (char *)(uintptr_t)mission_id,
      .total_steps = (int32_t)total_steps,
      .first_step = (int32_t)first_step,
      .speed_count = (int32_t)(total_steps - first_step),
      .speed_mps = (double *)(uintptr_t)(speed_mps + first_step),
  };
  const int64_t before[2] = {link->accepted, link->rejected};
  if (reconf_mission_t_publish(link->lcm, link->channels.mission_channel, &m) != 0) {
    snprintf(why, why_size, "publishing the mission failed");
    return -1;
  }
  if (wait_for(link, counted, before) != 0) {
    snprintf(why, why_size, "reconfd did not acknowledge the mission within %.0f ms",
             link->timeout_ms);
    return -1;
  }
  if (link->rejected > before[1]) {
    snprintf(why, why_size, "reconfd rejected the mission: %s", link->last_error);
    return -1;
  }
  return 0;
}

static int answered(const daemon_link_t *link, const void *arg) {
  const int64_t *sequence = arg;
  return link->answered_sequence == *sequence;
}

int daemon_link_decide(daemon_link_t *link, const char *mission_id, const rc_particles_t *set,
                       size_t step, int *configuration, int *status_code, double *round_trip_s,
                       char *why, size_t why_size) {
  reconf_health_estimate_t h;
  rc_status_t st = rc_message_health_fill(&h, &link->system, set, mission_id, ++link->sequence,
                                          (int32_t)step, daemon_now_us());
  if (st != RC_OK) {
    snprintf(why, why_size, "the estimate does not fit the system (%zu states, %zu parameters): %s",
             link->system.state_dim, link->system.param_dim, rc_strerror(st));
    return -1;
  }
  const double start = app_monotonic_s();
  if (reconf_health_estimate_t_publish(link->lcm, link->channels.health_channel, &h) != 0) {
    snprintf(why, why_size, "publishing the estimate failed");
    return -1;
  }
  if (wait_for(link, answered, &h.sequence) != 0) {
    snprintf(why, why_size, "no decision within %.0f ms (last daemon error: %s)",
             link->timeout_ms, link->last_error[0] ? link->last_error : "none");
    return -1;
  }
  *round_trip_s = app_monotonic_s() - start;
  *status_code = link->decision_status;
  if (link->decision_step != (int64_t)step) {
    snprintf(why, why_size, "the decision is for step %lld, not %zu",
             (long long)link->decision_step, step);
    return -1;
  }
  if (!link->decision_ok) {
    snprintf(why, why_size, "bad decision: %s", link->decision_why);
    return -1;
  }
  *configuration = link->decision_configuration;
  return 0;
}
