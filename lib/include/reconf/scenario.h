/* Scenarios: every parameter of a run: the mission, the vessel and the
 * system (groups of units, their models, the allowed configurations and
 * maintenance). The reference scenario (docs/reference.md) is built in; an
 * INI text can override any key or describe another system. Every key is
 * listed in docs/scenario.md, the system description in docs/system.md. */
#ifndef RECONF_SCENARIO_H
#define RECONF_SCENARIO_H

#include <stddef.h>

#include "reconf/mission.h"
#include "reconf/status.h"
#include "reconf/system.h"
#include "reconf/vessel.h"

typedef struct {
  rc_vessel_params_t vessel;
  rc_system_t system; /* units, models, priors, initial states, configurations */
  size_t steps;
  double speed_mps[RC_MAX_STEPS];
  /* Uncertain demand (docs/scenario.md): one standard deviation per step,
   * or one for every step (speed_sd_steps 1), or a fraction of each step's
   * speed; all 0 by default (the speeds are known). */
  size_t speed_sd_steps;
  double speed_sd_mps[RC_MAX_STEPS];
  double speed_sd_fraction;
  /* Sea states (docs/demand.md): sea_states weights and as many speed
   * factors (sea_factors, checked equal); none by default. */
  size_t sea_states;
  double sea_state_weight[RC_MAX_SEA_STATES];
  size_t sea_factors;
  double sea_state_speed_factor[RC_MAX_SEA_STATES];
} rc_scenario_t;

/* Where and why a scenario text was rejected. */
typedef struct {
  int line;          /* 1-based line of the offending entry, 0 when none applies */
  char section[48];  /* "" when none applies */
  char key[48];      /* "" when none applies */
  char message[200]; /* always set on error */
} rc_scenario_error_t;

/* The reference scenario. */
void rc_scenario_default(rc_scenario_t *scenario);

/* Apply the INI `text` on top of *scenario. Keys may appear once each; a
 * list value may continue on indented lines when a line ends with ','. On
 * any error *scenario is left unchanged, *err (if not NULL) says where and
 * why, and the return is RC_E_PARSE, RC_E_UNKNOWN_KEY or RC_E_INVALID_ARG
 * (a value out of range, or scenario-wide checks). */
rc_status_t rc_scenario_parse(rc_scenario_t *scenario, const char *text,
                              rc_scenario_error_t *err);

/* The same with the kinds a group may name given by a registry (kind.h;
 * NULL: the built-in kinds). The scenario's own kinds are always known. */
rc_status_t rc_scenario_parse_kinds(rc_scenario_t *scenario, const char *text,
                                    const rc_kinds_t *kinds, rc_scenario_error_t *err);

/* Checks that involve several keys (list lengths that must agree, ordered
 * tables, a mission the vessel model can solve). */
rc_status_t rc_scenario_validate(const rc_scenario_t *scenario, rc_scenario_error_t *err);

/* Each step's speed standard deviation for `steps` mean speeds `speeds`
 * under the scenario's rule (the per-step list by index, its single value,
 * or the fraction of each speed) into sd_mps[0..steps-1]. */
void rc_scenario_speed_sd(const rc_scenario_t *scenario, const double *speeds, size_t steps,
                          double *sd_mps);

/* Write the whole scenario as INI text that rc_scenario_parse reads back to
 * an identical scenario. Returns the length the full text needs (excluding
 * the terminating NUL), like snprintf; the text is complete when that is
 * below `size`. */
size_t rc_scenario_dump(const rc_scenario_t *scenario, char *buf, size_t size);

/* Build the mission (powers and demands per step) of a scenario. */
rc_status_t rc_scenario_mission(const rc_scenario_t *scenario, rc_mission_t *mission);

/* One key of a unit of `kind` set from its text as a group section of a
 * scenario sets it: a number, or a comma-separated list for a list key,
 * each value checked against the key's range and limits (a list that
 * shares its length with another keeps that length). On error *block is
 * unchanged and *err (if not NULL) names the kind (section) and the key:
 * RC_E_UNKNOWN_KEY, RC_E_PARSE or RC_E_INVALID_ARG. */
rc_status_t rc_scenario_set_kind_key(const rc_kind_t *kind, rc_kind_block_t *block,
                                     const char *key, const char *value,
                                     rc_scenario_error_t *err);

/* The checks a scenario makes on a unit once its keys are set: the kind's
 * checks across keys, then its model check over `steps` steps with the
 * unit carrying up to `max_load`. RC_E_INVALID_ARG with *err naming the key
 * at fault (for the model check: the first whose default makes it work,
 * "" when none alone does). */
rc_status_t rc_scenario_check_kind_unit(const rc_kind_t *kind, const rc_kind_block_t *block,
                                        size_t steps, double max_load,
                                        rc_scenario_error_t *err);

/* One documented key of the fixed sections, for docs and tests (a kind's
 * keys are in its table, kind.h). */
typedef struct {
  const char *section;
  const char *key;
  const char *unit;
  const char *meaning;
} rc_scenario_key_info_t;

/* The number of fixed keys, and key number `i` (NULL when out of range). */
size_t rc_scenario_key_count(void);
const rc_scenario_key_info_t *rc_scenario_key_info(size_t i);

/* The Markdown table of every key a group of `kind` has (the structure, the
 * kind's own keys with their defaults, ranges and limits, the constraints),
 * as docs/scenario.md carries it. Returns the length the full text needs,
 * like rc_scenario_dump. */
size_t rc_scenario_kind_keys_markdown(const rc_kind_t *kind, char *buf, size_t size);

#endif
