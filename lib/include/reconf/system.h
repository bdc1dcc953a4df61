/* The system: groups of redundant units in a power chain, each unit with its
 * own ratings, failure-model parameters, priors and initial state, and the
 * configurations (one non-empty subset of every group) the planner may
 * choose from, step by step. docs/system.md explains how to describe one.
 *
 * Every group is of one kind (kind.h: its units' failure model) and
 * delivers to one stage of the chain (rc_stage_t): in the reference the
 * shaft power P the mission asks for, or the electrical demand D_t = P /
 * eta + hotel that feeds it; in general any named quantity. The
 * reference vessel is the system with groups `engine` (E1, E2, boost_leak
 * generators) and `motor` (M1, M2, eccentricity motors):
 * rc_system_reference().
 *
 * Particle layout: every unit has its kind's state and parameter
 * dimensions, numbered in unit order (a unit's are contiguous). */
#ifndef RECONF_SYSTEM_H
#define RECONF_SYSTEM_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/kind.h"
#include "reconf/status.h"

/* Compile-time upper bounds; every size is computed from the system. */
#define RC_MAX_GROUPS 4
#define RC_MAX_GROUP_UNITS RC_KIND_MAX_GROUP_UNITS
#define RC_MAX_UNITS 16           /* over all groups */
#define RC_MAX_CONFIGURATIONS 1024
#define RC_MAX_STEPS 64
#define RC_MAX_STATE_DIM (2 * RC_MAX_UNITS)
#define RC_MAX_PARAM_DIM (2 * RC_MAX_UNITS)
#define RC_NAME_MAX 16            /* unit and group names, NUL included */
/* Longest configuration name: every unit name, '+' or '/' between, NUL. */
#define RC_CONFIGURATION_NAME_MAX (RC_MAX_UNITS * RC_NAME_MAX + 1)

/* A normal prior; draws below zero are clamped to zero (Eq. 21). */
typedef struct {
  double mean;
  double sd;
} rc_normal_prior_t;

typedef struct {
  char name[RC_NAME_MAX];
  size_t group;           /* its group's index */
  size_t state_dim;       /* its first state dimension in a particle set */
  size_t param_dim;       /* its first parameter dimension */
  rc_kind_block_t model;  /* its numbers, as its group's kind lays them out (kind.h) */
  /* Reconfiguration constraints (reconf/constraints.h), whole numbers of
   * steps kept as doubles for the scenario's key table: once started the
   * unit runs at least min_on_steps steps, once stopped it stays off at
   * least min_off_steps; 0 (or 1): no constraint. */
  double min_on_steps;
  double min_off_steps;
} rc_unit_t;

/* The chain's stages (docs/system.md, "The chain"): stage 0 is the
 * mission's, whose demand the mission gives at every step; stage k > 0
 * feeds stage k - 1, so its demand is D_k = D_{k-1} / efficiency_k +
 * load_k. Each stage carries one named quantity in its own unit ("shaft",
 * kW; "flow", m^3/h). The reference chain: shaft (P, the motors') fed by
 * electrical (D_t = P / eta + hotel, the generators'). */
#define RC_MAX_STAGES 4
#define RC_STAGE_UNIT_MAX 16 /* "m^3/h", NUL included */
typedef struct {
  char name[RC_NAME_MAX];
  char unit[RC_STAGE_UNIT_MAX];
  double efficiency; /* of its conversion into stage k - 1, in (0, 1]; 1 for stage 0 */
  double load;       /* its own load, drawn whatever the stage it feeds asks; 0 for stage 0 */
} rc_stage_t;

typedef struct {
  char name[RC_NAME_MAX];
  const rc_kind_t *kind; /* its units' failure model (kind.h) */
  size_t stage;          /* the chain stage it delivers (its index in sys->stage) */
  size_t first_unit;     /* its units are first_unit .. first_unit + units - 1 */
  size_t units;          /* 1 .. RC_MAX_GROUP_UNITS */
} rc_group_t;

/* One configuration: for every group, the bit mask of its units that run
 * (bit u: the group's unit u). */
typedef struct {
  uint8_t subset[RC_MAX_GROUPS];
} rc_configuration_t;

typedef struct {
  size_t groups;
  rc_group_t group[RC_MAX_GROUPS];
  size_t units;
  rc_unit_t unit[RC_MAX_UNITS];
  size_t stages; /* 1 .. RC_MAX_STAGES */
  rc_stage_t stage[RC_MAX_STAGES];
  size_t state_dim; /* == units */
  size_t param_dim;
  /* The configurations, in enumeration order (first group's subset most
   * significant, each group's subsets by increasing mask), less those the
   * description excludes. */
  size_t configurations;
  rc_configuration_t configuration[RC_MAX_CONFIGURATIONS];
  /* Steps (bit t: 0-based step t) on which each unit is out of service. */
  uint64_t maintenance[RC_MAX_UNITS];
  /* Configuration switches a mission allows (reconf/constraints.h), a whole
   * number; 0: no limit. */
  double max_switches;
} rc_system_t;

/* The index of the stage with this name in `sys`'s chain, or -1. */
int rc_system_find_stage(const rc_system_t *sys, const char *name);

/* Set the chain to the reference's: shaft (kW) fed by electrical (kW) with
 * efficiency eta 0.85 and hotel load 6 kW. */
void rc_system_reference_chain(rc_system_t *sys);


/* A unit's kind, its state at step 0 in dimension d of its own (0 ..
 * kind->states - 1), and the prior of its parameter d. */
const rc_kind_t *rc_system_unit_kind(const rc_system_t *sys, size_t unit);
double rc_system_initial_state(const rc_system_t *sys, size_t unit, size_t d);
rc_normal_prior_t rc_system_prior(const rc_system_t *sys, size_t unit, size_t d);

/* Set a unit up as its kind's defaults (kind.h) with this name. */
void rc_system_unit_defaults(rc_unit_t *unit, const rc_kind_t *kind, const char *name);

/* The reference vessel: groups engine (E1, E2, boost_leak) and motor (M1,
 * M2, eccentricity), every value of the reference scenario, 9 configurations. */
void rc_system_reference(rc_system_t *sys);

/* Lay out a system whose groups and units (names, kinds, unit counts,
 * parameters) are filled in: unit indices, state and parameter dimensions,
 * and every combination of non-empty subsets as its configurations; no
 * maintenance (a fresh layout clears it).
 * RC_E_INVALID_ARG (with *why) for a group without units or with more than
 * RC_MAX_GROUP_UNITS, too many units, or more than RC_MAX_CONFIGURATIONS
 * combinations. */
rc_status_t rc_system_layout(rc_system_t *sys, const char **why);

/* Keep only the configurations for which keep[i] is non-zero (indices of the
 * current list); order is kept. RC_E_INVALID_ARG if none would be left. */
rc_status_t rc_system_restrict(rc_system_t *sys, const unsigned char *keep);

/* The unit with this name, or -1. */
int rc_system_find_unit(const rc_system_t *sys, const char *name);

/* The group with this name, or -1. */
int rc_system_find_group(const rc_system_t *sys, const char *name);

/* Non-zero when unit `unit` runs in configuration `c`. */
int rc_system_runs(const rc_system_t *sys, size_t c, size_t unit);

/* Non-zero when configuration `c` may be applied at step `step`: it is in
 * the list and runs no unit that is in maintenance then. */
int rc_system_allowed(const rc_system_t *sys, size_t c, size_t step);

/* The configurations allowed at `step`, in list order, into `out` (room for
 * sys->configurations). Returns how many. */
size_t rc_system_allowed_list(const rc_system_t *sys, size_t step, uint16_t *out);

/* The configuration that runs every unit (the standard configuration), or
 * -1 when the list does not hold it. */
int rc_system_standard(const rc_system_t *sys);

/* The fallback for step `step` when planning is impossible: the standard
 * configuration when allowed, else the allowed configuration running the
 * most units (the first of those), else -1. */
int rc_system_fallback(const rc_system_t *sys, size_t step);

/* Name of configuration `c`: unit names of each group joined by '+', groups
 * in order joined by '/' ("E1+E2/M2"). Returns buf. */
char *rc_system_configuration_name(const rc_system_t *sys, size_t c, char *buf, size_t size);

/* Parse a configuration name as printed (spaces around separators allowed)
 * into its index in the list. RC_E_PARSE for malformed text or an unknown
 * unit, RC_E_NOT_FOUND for a well-formed configuration that is not in the
 * list. */
rc_status_t rc_system_configuration_parse(const rc_system_t *sys, const char *text, int *index);

/* Parse a configuration into its subsets without looking it up in the list
 * (for allowed/forbidden lists, which name configurations before the list is
 * restricted). Errors as rc_system_configuration_parse, *why says what. */
rc_status_t rc_system_configuration_subsets(const rc_system_t *sys, const char *text,
                                            rc_configuration_t *out, const char **why);

/* The list index of a configuration given by its subsets, or -1. */
int rc_system_configuration_index(const rc_system_t *sys, const rc_configuration_t *cfg);

/* What state dimension `dim` (is_state non-zero) or parameter dimension
 * `dim` holds, as its unit's name and the quantity: "M1 eccentricity",
 * "E2 leak_area_m2", "E2 c_n", "M1 alpha"; "?" for a dimension the system
 * does not have. Returns buf. */
const char *rc_system_dim_label(const rc_system_t *sys, int is_state, size_t dim, char *buf,
                                size_t size);

/* A 64-bit FNV-1a fingerprint of everything that defines the system's
 * particle layout and models (groups, kinds, unit names and every
 * parameter, the configuration list, maintenance and the reconfiguration
 * constraints when any is set), so that a health
 * estimate made for another system is recognised. */
uint64_t rc_system_fingerprint(const rc_system_t *sys);

#endif
