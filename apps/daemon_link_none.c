/* reconf-sim's side of the link to reconfd in a build without LCM
 * (RECONF_WITH_LCM=OFF, docs/packaging.md): there is no reconfd and no
 * transport, so opening the link fails with a reason that says so, and
 * --policy daemon exits 1 before the mission starts. The other calls are
 * never reached without an open link. */
#include "daemon_link.h"

#include <stdio.h>

daemon_link_t *daemon_link_open(const char *url, const rc_system_t *sys, double timeout_ms,
                                char *why, size_t why_size) {
  (void)sys;
  (void)timeout_ms;
  snprintf(why, why_size,
           "cannot reach reconfd at %s: this reconf-sim was built without LCM "
           "(RECONF_WITH_LCM=OFF)",
           url);
  return NULL;
}

void daemon_link_close(daemon_link_t *link) { (void)link; }

void daemon_link_set_speed_sd(daemon_link_t *link, const double *sd_mps, size_t steps) {
  (void)link;
  (void)sd_mps;
  (void)steps;
}

void daemon_link_set_sea_states(daemon_link_t *link, const double *weights, const double *factors,
                                size_t count) {
  (void)link;
  (void)weights;
  (void)factors;
  (void)count;
}

int daemon_link_send_mission(daemon_link_t *link, const char *mission_id, const double *speed_mps,
                             size_t total_steps, size_t first_step, char *why, size_t why_size) {
  (void)link;
  (void)mission_id;
  (void)speed_mps;
  (void)total_steps;
  (void)first_step;
  snprintf(why, why_size, "built without LCM (RECONF_WITH_LCM=OFF)");
  return -1;
}

int daemon_link_decide(daemon_link_t *link, const char *mission_id, const rc_particles_t *estimate,
                       size_t step, int *configuration, int *status_code, double *round_trip_s,
                       char *why, size_t why_size) {
  (void)link;
  (void)mission_id;
  (void)estimate;
  (void)step;
  (void)configuration;
  (void)status_code;
  (void)round_trip_s;
  snprintf(why, why_size, "built without LCM (RECONF_WITH_LCM=OFF)");
  return -1;
}

int daemon_link_advice(daemon_link_t *link, rc_advice_t *out, char *why, size_t why_size) {
  (void)link;
  (void)out;
  snprintf(why, why_size, "built without LCM (RECONF_WITH_LCM=OFF)");
  return -1;
}
