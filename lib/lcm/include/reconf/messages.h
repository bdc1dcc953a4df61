/* LCM messages (lcmtypes/) to and from the library's types, with every
 * field of every incoming message validated before use. Bad input is
 * answered with RC_E_INVALID_ARG and a message naming the field; what was
 * accepted before is never changed by a rejected message.
 *
 * The messages carry the system generically: a health estimate has
 * state_dim x particle_count states and param_dim x particle_count
 * parameters in the system's dimension order (system.h) and the system's
 * fingerprint (rc_system_fingerprint); a decision names its configuration by
 * index into the system's list, by name and unit by unit. */
#ifndef RECONF_MESSAGES_H
#define RECONF_MESSAGES_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/mission.h"
#include "reconf/particles.h"
#include "reconf/planner.h"
#include "reconf/status.h"
#include "reconf/system.h"
#include "reconf/vessel.h"
#include "reconf/advice.h"
#include "reconf_advice_t.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

#define RC_MISSION_ID_MAX 64

/* The mission as last accepted. */
typedef struct {
  int known;
  char id[RC_MISSION_ID_MAX];
  rc_mission_t mission;
} rc_mission_state_t;

/* Accept a mission message into *state: a new mission (another id, or none
 * known) must start at first_step 0; an update of the known mission keeps
 * its total_steps and replaces the speeds from first_step on, with their
 * standard deviations (speed_sd_count 0: those speeds are known; the steps
 * before first_step keep theirs) and the mission's sea states (the
 * message's set replaces the known one, so an update with sea_state_count
 * 0 clears them; docs/deployment.md says why). The speeds are
 * converted to demands with the vessel model and the system's electrical
 * chain (rc_mission_build). On error *state is unchanged and `why`
 * (why_size bytes) says which field. */
rc_status_t rc_message_mission_apply(rc_mission_state_t *state, const reconf_mission_t *msg,
                                     const rc_vessel_params_t *vessel, const rc_system_t *sys,
                                     char *why, size_t why_size);

/* The same for a mission of either form (mission.h): for a demand mission
 * the message's speed_mps[] and speed_sd_mps[] are stage 0's demands and
 * their standard deviations, in its unit, 0 to RC_MAX_DEMAND, and the sea
 * states' factors scale the demands (the vessel is not used and may be NULL).
 * rc_message_mission_apply is this with RC_MISSION_SPEEDS. */
rc_status_t rc_message_mission_apply_form(rc_mission_state_t *state, const reconf_mission_t *msg,
                                          rc_mission_form_t form,
                                          const rc_vessel_params_t *vessel,
                                          const rc_system_t *sys, char *why, size_t why_size);

/* Decoding raw packet bytes. Every decoder below first checks the bytes
 * against the type's wire layout with the daemon's limits (rc_wire_check,
 * reconf/wire.h: the LCM type hash, every count inside its bounds and
 * consistent with the byte count, every string 1..its maximum bytes and
 * NUL-terminated, booleans 0 or 1, no trailing bytes), without allocating;
 * only bytes that passed reach lcm-gen's decoder, which then reads exactly
 * them and cannot fail. Nothing from a packet is used before that. On
 * success *out must be released with the type's lcm-gen
 * <type>_decode_cleanup; on error *out is zeroed, needs no cleanup, and
 * `why` names the type and the field.
 *
 * A health estimate also needs 1 <= particle_count <= max_particles,
 * state_dim <= RC_MAX_STATE_DIM, param_dim <= RC_MAX_PARAM_DIM and a
 * weight_count of 0 or particle_count (lcm-gen's decoder cannot be cleaned
 * up after failing inside a 2-D array, so it must never fail). */
rc_status_t rc_message_health_decode(const void *data, size_t size, size_t max_particles,
                                     reconf_health_estimate_t *out, char *why, size_t why_size);

/* A mission: mission_id 1..RC_MISSION_ID_MAX bytes, speed_count
 * 0..RC_MAX_STEPS, speed_sd_count 0 or speed_count, sea_state_count
 * 0..RC_MAX_SEA_STATES (rc_message_mission_apply checks the values). */
rc_status_t rc_message_mission_decode(const void *data, size_t size, reconf_mission_t *out,
                                      char *why, size_t why_size);

/* A decision: unit_count 0..RC_MAX_UNITS, plan_steps 0..RC_MAX_STEPS, its
 * names and status_text bounded (rc_message_decision_read checks the
 * values). */
rc_status_t rc_message_decision_decode(const void *data, size_t size, reconf_decision_t *out,
                                       char *why, size_t why_size);

/* A status (heartbeat): alive 0 or 1, last_error bounded. */
rc_status_t rc_message_status_decode(const void *data, size_t size, reconf_status_t *out,
                                     char *why, size_t why_size);

/* Read a health estimate for the known mission and the system `sys` into
 * `out` (laid out for `sys`; its capacity bounds the particle count).
 * Checks: the mission is known and the id matches; the step lies in the
 * mission; the sequence is above `last_sequence`; system_fingerprint is
 * rc_system_fingerprint(sys) and state_dim, param_dim are the system's (an
 * estimate for another system is refused saying so); 1 <= particle_count
 * <= capacity; every array present; every value finite; states and
 * parameters >= 0; weight_count 0 (equal weights) or particle_count,
 * weights >= 0 with a positive sum (they are normalised). A bad value is
 * named by array, dimension and particle, with the unit it belongs to
 * ("states[2][5] (M1 eccentricity)"). On error `out` is unchanged;
 * RC_E_SIZE_MISMATCH when `out` is not laid out for `sys`. */
rc_status_t rc_message_health_read(const reconf_health_estimate_t *msg,
                                   const rc_mission_state_t *mission, const rc_system_t *sys,
                                   int64_t last_sequence, rc_particles_t *out, char *why,
                                   size_t why_size);

/* Fill an estimate message from the used particles of `set` (laid out for
 * `sys`): its arrays point into the set (nothing is copied, the set must
 * outlive msg; so must mission_id), weights are sent unless they are all
 * equal. RC_E_SIZE_MISMATCH when the set's dimensions are not the
 * system's, RC_E_INVALID_ARG for an empty set. */
rc_status_t rc_message_health_fill(reconf_health_estimate_t *msg, const rc_system_t *sys,
                                   const rc_particles_t *set, const char *mission_id,
                                   int64_t sequence, int32_t step, int64_t timestamp_us);

/* Storage for the arrays and the name a decision message points to. */
typedef struct {
  int16_t configuration[RC_MAX_STEPS];
  double risk[RC_MAX_STEPS];
  int8_t unit_on[RC_MAX_UNITS];
  char name[RC_CONFIGURATION_NAME_MAX];
  /* the root's alternatives (rc_message_decision_explain) */
  int16_t alt_configuration[RC_MAX_CONFIGURATIONS];
  int64_t alt_visits[RC_MAX_CONFIGURATIONS];
  double alt_value[RC_MAX_CONFIGURATIONS];
  double alt_risk[RC_MAX_CONFIGURATIONS];
  double alt_success[RC_MAX_CONFIGURATIONS];
  int16_t alt_exact[RC_MAX_CONFIGURATIONS];
} rc_decision_storage_t;

/* Fill a decision message for `sys` from a plan, or (plan NULL) for a
 * fallback: then `fallback` is the configuration sent, with no plan beyond
 * this step and risks of -1, meaning "not predicted". A configuration of -1
 * (the step allows none) is sent as index -1, name "none" and every unit
 * off. Strings are not copied: mission_id and status_text must outlive msg,
 * and so must storage. */
void rc_message_decision_fill(reconf_decision_t *msg, rc_decision_storage_t *storage,
                              const rc_system_t *sys, const rc_plan_t *plan, int fallback,
                              const char *mission_id, int32_t step, int64_t health_sequence,
                              int64_t timestamp_us, int32_t status_code,
                              const char *status_text);

/* Add the root's alternatives (rc_planner_root_alternatives;
 * count <= RC_MAX_CONFIGURATIONS, more are cut) to a decision filled from a
 * plan, into the same storage: an alternative with no visits is sent with
 * value 0, one with no continuation with risk -1. */
void rc_message_decision_explain(reconf_decision_t *msg, rc_decision_storage_t *storage,
                                 const rc_alternative_t *alternatives, size_t count);

/* Check a decision received for `sys` at mission step `step` and give its
 * configuration: the fingerprint is the system's; the configuration is -1
 * only when the step allows none, otherwise an index in the list that is
 * allowed at the step (not forbidden, no unit in maintenance); its name
 * and unit_on agree with the index (unit_count is the system's); the
 * alternatives, when there are any, are the step's allowed configurations
 * in index order (on a system with reconfiguration constraints, any of them
 * in index order, the decision's among them: the sender's history may admit
 * fewer, docs/constraints.md), with visits >= 0
 * adding up to `iterations`, finite values <= 0, continuation risks -1 or
 * in [0, plan_steps] and exact flags 0 or 1. On error
 * *configuration is unchanged and `why` says what is wrong. */
rc_status_t rc_message_decision_read(const reconf_decision_t *msg, const rc_system_t *sys,
                                     size_t step, int *configuration, char *why,
                                     size_t why_size);

/* ---- mission advice (docs/advice.md; lib/lcm/advice_message.c) ---- */

/* An advice: speed_count 1..RC_MAX_STEPS, mission_id bounded
 * (rc_message_advice_read checks the values). */
rc_status_t rc_message_advice_decode(const void *data, size_t size, reconf_advice_t *out,
                                     char *why, size_t why_size);

/* Storage for the arrays an advice message points to. */
typedef struct {
  double speed[RC_MAX_STEPS];
  int16_t configuration[RC_MAX_STEPS];
  double risk[RC_MAX_STEPS];
} rc_advice_storage_t;

/* Fill an advice message from `advice` (sought) for `sys`; mission_id and
 * storage must outlive msg. */
void rc_message_advice_fill(reconf_advice_t *msg, rc_advice_storage_t *storage,
                            const rc_system_t *sys, const rc_advice_t *advice,
                            const char *mission_id, int64_t health_sequence,
                            int64_t timestamp_us);

/* Check an advice received for `sys` at step `step` and give the advised
 * speeds of the whole mission: the fingerprint is the system's, the step
 * is `step`, step + speed_count <= RC_MAX_STEPS, the speeds finite in
 * 0..RC_MAX_SPEED_MPS, the successes in [0, 1], distances finite >= 0
 * (given_up_m <= lowered_m), added_steps 0..speed_count, changed_steps
 * 0..speed_count, every plan configuration -1 or an index in the system's
 * list allowed at its step, the risks in [0, 1], advice_s finite >= 0. `speed_mps` (room for
 * RC_MAX_STEPS) gets speeds [0, step) from `current` (the mission as
 * known) and the advised ones after, *steps their count. On error nothing
 * is written and `why` says which field. */
rc_status_t rc_message_advice_read(const reconf_advice_t *msg, const rc_system_t *sys,
                                   size_t step, const double *current, double *speed_mps,
                                   size_t *steps, char *why, size_t why_size);

#endif
