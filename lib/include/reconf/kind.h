/* A unit kind: one failure model, described by one table (docs/kinds.md).
 *
 * A kind says what a unit of it is made of (its state and parameter
 * dimensions, with labels and units), which scenario keys set it (with
 * defaults, ranges, limits and units: the parser, the scenario dump, the
 * docs' key table and the message checks all read this table), how its
 * parameters are drawn (a normal prior per parameter dimension, clamped at
 * zero, Eq. 21), how a group of its units steps over every particle of a
 * set for one mission step, what a unit can deliver in a state, whether it
 * has failed, its wear, and how a sensor reads it.
 *
 * A unit's numbers live in its block (rc_kind_block_t): the bytes of a
 * struct of the kind's own, which the keys address by offset. The block is
 * read and written by copying (rc_kind_value, rc_kind_set_value, or memcpy
 * of the whole struct), never through a pointer to the kind's struct: C's
 * effective-type rules make that undefined, and compilers do reorder such
 * reads. The library never looks into a block except through the table.
 *
 * The kinds a scenario may name are given by a registry (rc_kinds_t): the
 * built-in kinds (rc_kinds_builtin), and a program's own, added with one call
 * (rc_kinds_add) before it parses a scenario. A registry is a value the
 * caller owns; there is no global list. */
#ifndef RECONF_KIND_H
#define RECONF_KIND_H

#include <stddef.h>
#include <string.h>

#include "reconf/status.h"

/* Per unit: state and parameter dimensions, scenario keys, block bytes. */
#define RC_KIND_MAX_STATES 8
#define RC_KIND_MAX_PARAMS 8
#define RC_KIND_MAX_KEYS 40
#define RC_KIND_BLOCK_BYTES 640
/* Units of one group (every group is of one kind). */
#define RC_KIND_MAX_GROUP_UNITS 8
/* Kinds one registry holds, and the longest kind name (NUL included). */
#define RC_KINDS_MAX 16
#define RC_KIND_NAME_MAX 24

/* A unit's numbers: the kind's own struct, stored in place. */
typedef union {
  double align_double;
  size_t align_size;
  unsigned char bytes[RC_KIND_BLOCK_BYTES];
} rc_kind_block_t;

/* What a key's values must satisfy (on top of its limits). */
typedef enum {
  RC_RANGE_NONNEG,     /* x >= 0 */
  RC_RANGE_POSITIVE,   /* x > 0 */
  RC_RANGE_FRACTION,   /* 0 <= x < 1 */
  RC_RANGE_UNIT,       /* 0 <= x <= 1 */
  RC_RANGE_EFFICIENCY, /* 0 < x <= 1 */
  RC_RANGE_STEPS,      /* a whole number 0 .. RC_MAX_STEPS */
  RC_RANGE_SEA_WEIGHT, /* 0 < x <= RC_SEA_WEIGHT_MAX */
  RC_RANGE_SEA_FACTOR, /* 0 < x <= RC_SEA_FACTOR_MAX */
} rc_range_t;

/* One scenario key of a kind. Its values are doubles at `offset` in the
 * block; a list (max_len > 1) keeps its length, a size_t, at count_offset.
 * Two lists may share one length (then they must be given alike). */
typedef struct {
  const char *name;    /* e.g. "rated_power_kw" */
  const char *unit;    /* "kW", "1" for a pure number */
  const char *meaning; /* one line, for the docs' key table */
  rc_range_t range;
  double lo, hi;  /* sane limits: the smallest non-zero value (0: none), the largest */
  int group_wide; /* one value for the whole group: only in the group's section */
  size_t offset;
  size_t max_len;      /* 1: a number */
  size_t count_offset; /* lists only */
} rc_kind_key_t;

/* How a sensor reads a state dimension (the particle filter's reading
 * model, docs/monitor.md). */
typedef enum {
  RC_READING_NONE,       /* not read */
  RC_READING_NORMAL,     /* r = x + N(0, s^2) */
  RC_READING_LOG_NORMAL, /* r = max(x, 1e-300) exp(N(0, s^2)) */
} rc_reading_t;

typedef struct rc_kind rc_kind_t;

/* One state dimension of a unit. */
typedef struct {
  const char *label; /* "leak_area_m2": names it in messages and labels */
  const char *unit;
  size_t initial_offset; /* block offset of its value at step 0 (Eq. 19) */
  rc_reading_t reading;
  size_t noise_offset; /* block offset of the reading's s (not for NONE) */
} rc_kind_state_t;

/* One parameter dimension of a unit, with its normal prior's keys. */
typedef struct {
  const char *label; /* "c_p" */
  const char *unit;
  size_t mean_offset, sd_offset; /* block offsets of the prior's mean and sd */
} rc_kind_param_t;

/* One group's step over a particle set (the kind's step function): every
 * array holds `count` values, one per particle. States are stepped in
 * place; parameters never change along a step (Eq. 8). */
typedef struct {
  size_t count;
  size_t units;
  double *state[RC_KIND_MAX_GROUP_UNITS][RC_KIND_MAX_STATES];
  const double *param[RC_KIND_MAX_GROUP_UNITS][RC_KIND_MAX_PARAMS];
  /* The share of the group's demand unit k carries in each particle (0
   * when it is off or has failed), in the group's quantity, and that share
   * as a fraction of the group's demand. */
  const double *load[RC_KIND_MAX_GROUP_UNITS];
  const double *fraction[RC_KIND_MAX_GROUP_UNITS];
  unsigned char running[RC_KIND_MAX_GROUP_UNITS]; /* commanded on */
  /* Non-zero: a rollout asks for the kind's cheaper fixed-step integrator
   * with this many substeps (kinds without one ignore it); 0: its exact one. */
  unsigned cheap_substeps;
} rc_kind_step_t;

struct rc_kind {
  const char *name;    /* what a scenario's `kind =` names */
  const char *summary; /* one line for the docs */
  /* The unit its capacity and load are in ("kW", "m^3/h"), and the name of
   * the chain stage its groups deliver to unless a group says otherwise
   * (`delivers`, docs/system.md): the stage must carry the same unit. */
  const char *capacity_unit;
  const char *delivers;
  size_t block_bytes; /* sizeof the kind's struct, <= RC_KIND_BLOCK_BYTES */
  size_t states;
  const rc_kind_state_t *state;
  size_t params;
  const rc_kind_param_t *param;
  size_t keys;
  const rc_kind_key_t *key;

  /* The block of a unit nobody has described: every key at its default. */
  void (*defaults)(rc_kind_block_t *block);
  /* The same as data, used when `defaults` is NULL: a kind built while the
   * program runs (a Python kind, docs/python.md) has no function of its own
   * to write it, and its block carries what its functions need to find
   * their kind (they are given only the block). */
  const rc_kind_block_t *default_block;
  /* The model at the block's extremes, once every key is in its range and
   * limits: non-zero when it works over a mission of `steps` steps with a
   * unit carrying up to `max_load` (and up to its rating); else 0 with *why
   * saying what breaks. The scenario then names the key whose default
   * makes it work. */
  int (*check)(const rc_kind_block_t *block, size_t steps, double max_load, const char **why);
  /* Checks across keys (an ordered table): NULL when they hold, else the
   * key at fault with *why. NULL: none. */
  const char *(*check_keys)(const rc_kind_block_t *block, const char **why);

  /* The weight a unit's share of its group's demand is in proportion to. */
  double (*rating)(const rc_kind_block_t *block);
  /* What a running unit in state x (its state dimensions) can deliver. */
  double (*capacity)(const rc_kind_block_t *block, const double *x);
  /* Non-zero when the unit in state x has failed: it carries nothing and
   * its share goes to the others. NULL: units of this kind never fail
   * outright (their capacity falls instead). */
  int (*failed)(const rc_kind_block_t *block, const double *x);
  /* Optional vectorised forms of capacity and failed over `n` particles
   * (x[d][i]: dimension d of particle i), which the chain's inner loops
   * use when given; they must give exactly what the point forms give:
   * capacity_add adds each particle's capacity to acc[i], failed_set sets
   * bit `bit` of mask[i] for each particle that has not failed. */
  void (*capacity_add)(const rc_kind_block_t *block, const double *const *x, size_t n,
                       double *acc);
  void (*running_set)(const rc_kind_block_t *block, const double *const *x, size_t n,
                      unsigned bit, unsigned *mask);
  /* Where state dimension d measures wear: the value of a new unit and the
   * value at which it has failed (they differ); returns 0 for a dimension
   * that does not (a temperature). A value's wear is (x - new) / (failed -
   * new), 0 new .. 1 failed, linear so that wear added over particles is the
   * wear of the added mean; a unit's wear is the largest of its
   * dimensions'. NULL: no dimension measures wear. */
  int (*wear_range)(const rc_kind_block_t *block, size_t d, double *new_value,
                    double *failed_value);
  /* Bounds for the search (model.h's group_safe): what a new unit can
   * deliver (an upper bound), and what it can deliver at its worst
   * reachable state (a lower bound), which holds for a particle when
   * `bounded` says its state lies where the bound was derived (NULL:
   * everywhere). */
  double (*new_capacity)(const rc_kind_block_t *block);
  double (*worst_capacity)(const rc_kind_block_t *block);
  int (*bounded)(const rc_kind_block_t *block, const double *x);

  /* A group's workspace for sets of `count` particles (the integrator and
   * its vectors, allocated here once), or NULL on failure; blocks[k] is
   * unit k's. NULL `create`: the kind needs none. */
  void *(*create)(const rc_kind_block_t *const *blocks, size_t units, size_t count);
  void (*destroy)(void *work);
  /* One mission step of the group over every particle. On error the
   * states are unchanged. */
  rc_status_t (*step)(void *work, const rc_kind_block_t *const *blocks, rc_kind_step_t *s);
  /* The same for one point estimate of one unit (rollouts): x stepped in
   * place, theta its parameters. */
  void (*point_step)(const rc_kind_block_t *block, double *x, const double *theta, double load,
                     double fraction, int running);
};

/* A block's double at `offset` (a copy: see the block's note above). */
static inline double rc_kind_value(const rc_kind_block_t *block, size_t offset) {
  double x;
  memcpy(&x, block->bytes + offset, sizeof x);
  return x;
}

static inline void rc_kind_set_value(rc_kind_block_t *block, size_t offset, double x) {
  memcpy(block->bytes + offset, &x, sizeof x);
}

/* The wear of value `value` of state dimension d (0 when d does not
 * measure wear), and a unit's wear in state x: the largest of its
 * dimensions' (0 if none). */
double rc_kind_state_wear(const rc_kind_t *kind, const rc_kind_block_t *block, size_t d,
                          double value);
double rc_kind_unit_wear(const rc_kind_t *kind, const rc_kind_block_t *block, const double *x);

/* Fill `block` with the kind's defaults: its defaults function, or a copy
 * of its default block. Every caller goes through here. */
void rc_kind_defaults(const rc_kind_t *kind, rc_kind_block_t *block);

/* Non-zero when the table is usable: a name, dimensions within bounds, the
 * functions a kind must have, every offset inside its block; *why otherwise. */
int rc_kind_valid(const rc_kind_t *kind, const char **why);

/* The key of `kind` with this name, or NULL. */
const rc_kind_key_t *rc_kind_find_key(const rc_kind_t *kind, const char *name);

/* The kinds a scenario may name. */
typedef struct {
  size_t count;
  const rc_kind_t *kind[RC_KINDS_MAX];
} rc_kinds_t;

/* A registry with the built-in kinds: boost_leak, eccentricity,
 * battery_eol, paris_crack and centrifugal_pump. */
void rc_kinds_builtin(rc_kinds_t *kinds);

/* Add a kind (kept by pointer: it must outlive every system that uses it).
 * RC_E_INVALID_ARG (with *why) for a table rc_kind_valid refuses or a name
 * already there, RC_E_CAPACITY when the registry is full. */
rc_status_t rc_kinds_add(rc_kinds_t *kinds, const rc_kind_t *kind, const char **why);

/* The kind with this name, or NULL. */
const rc_kind_t *rc_kinds_find(const rc_kinds_t *kinds, const char *name);

/* The built-in kinds' tables. */
extern const rc_kind_t rc_kind_boost_leak;
extern const rc_kind_t rc_kind_eccentricity;
extern const rc_kind_t rc_kind_battery_eol;
extern const rc_kind_t rc_kind_centrifugal_pump;
extern const rc_kind_t rc_kind_paris_crack;

#endif
