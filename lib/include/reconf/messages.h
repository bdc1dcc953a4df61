/* LCM messages (lcmtypes/) to and from the library's types, with every
 * field of every incoming message validated before use. Bad input is
 * answered with RC_E_INVALID_ARG and a message naming the field; what was
 * accepted before is never changed by a rejected message. */
#ifndef RECONF_MESSAGES_H
#define RECONF_MESSAGES_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/mission.h"
#include "reconf/particles.h"
#include "reconf/planner.h"
#include "reconf/status.h"
#include "reconf/vessel.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"

#define RC_MISSION_ID_MAX 64

/* The mission as last accepted. */
typedef struct {
  int known;
  char id[RC_MISSION_ID_MAX];
  rc_mission_t mission;
} rc_mission_state_t;

/* Accept a mission message into *state: a new mission (another id, or none
 * known) must start at first_step 0; an update of the known mission keeps
 * its total_steps and replaces the speeds from first_step on. The speeds are
 * converted to demands with the vessel and propulsion models. On error
 * *state is unchanged and `why` (why_size bytes) says which field. */
rc_status_t rc_message_mission_apply(rc_mission_state_t *state, const reconf_mission_t *msg,
                                     const rc_vessel_params_t *vessel,
                                     const rc_propulsion_params_t *propulsion, char *why,
                                     size_t why_size);

/* Read a health estimate for the known mission into `out` (its capacity
 * bounds the particle count). Checks: the mission is known and the id
 * matches; the step lies in the mission; the sequence is above
 * `last_sequence`; 1 <= particle_count <= capacity; every array present;
 * every value finite; states and parameters >= 0; weight_count 0 (equal
 * weights) or particle_count, weights >= 0 with a positive sum (they are
 * normalised). On error `out` is unchanged. */
rc_status_t rc_message_health_read(const reconf_health_estimate_t *msg,
                                   const rc_mission_state_t *mission, int64_t last_sequence,
                                   rc_particles_t *out, char *why, size_t why_size);

/* Storage for the plan arrays a decision message points to. */
typedef struct {
  int8_t engines[RC_MAX_STEPS];
  int8_t motors[RC_MAX_STEPS];
  double risk[RC_MAX_STEPS];
} rc_decision_storage_t;

/* Fill a decision message from a plan (plan may be NULL for a fallback: then
 * `fallback` is the configuration sent, with no plan beyond this step and
 * risks of -1, meaning "not predicted").
 * Strings are not copied: mission_id and status_text must outlive msg. */
void rc_message_decision_fill(reconf_decision_t *msg, rc_decision_storage_t *storage,
                              const rc_plan_t *plan, rc_configuration_t fallback,
                              const char *mission_id, int32_t step, int64_t health_sequence,
                              int64_t timestamp_us, int32_t status_code,
                              const char *status_text);

#endif
