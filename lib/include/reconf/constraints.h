/* Reconfiguration constraints (docs/constraints.md): a unit that starts
 * stays on for a minimum number of steps, a unit that stops stays off for a
 * minimum number of steps, and a mission allows at most a number of
 * configuration switches. What a step allows then depends on the
 * configurations applied before it, which an rc_history_t sums up.
 *
 * The rules see configurations only as sets of running units (a bit mask
 * per configuration), so the planner can use them without knowing the
 * system behind its model (model.h). When the constraints leave none of a
 * step's allowed configurations (a maintenance window stops a unit before
 * its minimum on-time, or the switch budget is spent and the current
 * configuration is in maintenance), maintenance wins: the step allows every
 * configuration maintenance allows, and the switch still counts. */
#ifndef RECONF_CONSTRAINTS_H
#define RECONF_CONSTRAINTS_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/system.h"

/* A run length that satisfies every minimum: the state of a unit before
 * anything is known about it (a mission's start, a history given only as
 * the previous configuration). */
#define RC_RUN_LONG 255u

/* The rules of one system, in the planner's terms. */
typedef struct {
  int active;                 /* some rule is set; 0: everything below is unused */
  size_t units;
  size_t configurations;
  uint16_t on[RC_MAX_CONFIGURATIONS]; /* bit u: unit u runs in configuration c */
  uint8_t min_on[RC_MAX_UNITS];       /* steps a started unit stays on (0, 1: none) */
  uint8_t min_off[RC_MAX_UNITS];      /* steps a stopped unit stays off (0, 1: none) */
  unsigned max_switches;              /* configuration changes per mission; 0: no limit */
} rc_constraints_t;

/* What the rules need of the steps before: the configuration applied at the
 * previous step, the switches so far, and how many steps each unit has been
 * in its current state (on or off), capped at RC_RUN_LONG. */
typedef struct {
  int last;          /* -1: none (then every configuration is permitted) */
  unsigned switches; /* configuration changes counted so far */
  uint8_t run[RC_MAX_UNITS];
} rc_history_t;

/* Non-zero when `sys` sets some rule: a max_switches, or a unit's
 * min_on_steps or min_off_steps above 1. */
int rc_constraints_any(const rc_system_t *sys);

/* The rules of `sys` (its units' min_on_steps, min_off_steps and the
 * system's max_switches). */
void rc_constraints_from_system(rc_constraints_t *k, const rc_system_t *sys);

/* A history with `last` (-1: none) as the previous configuration, no
 * switch counted and every unit in its state long enough. */
void rc_history_start(rc_history_t *h, int last);

/* Non-zero when configuration `c` may follow history `h` (k inactive or
 * h->last < 0: always). */
int rc_constraints_permits(const rc_constraints_t *k, const rc_history_t *h, int c);

/* Add configuration `c` (applied at the next step) to `h`; -1 (a step with
 * no configuration) forgets the history (rc_history_start(h, -1) with the
 * switches kept). */
void rc_history_push(const rc_constraints_t *k, rc_history_t *h, int c);

/* The configurations of allowed[0..count-1] that `h` permits, into `out`
 * (room for count), order kept; when none is permitted, all of them
 * (maintenance wins). Returns how many (count when k is inactive). */
size_t rc_constraints_filter(const rc_constraints_t *k, const rc_history_t *h,
                             const uint16_t *allowed, size_t count, uint16_t *out);

/* Non-zero when `c` is in what rc_constraints_filter would give. */
int rc_constraints_admits(const rc_constraints_t *k, const rc_history_t *h,
                          const uint16_t *allowed, size_t count, int c);

/* A configuration for the next step that the rules admit: `preferred` if
 * admitted, else the previous one if admitted (staying breaks no rule),
 * else the first admitted; -1 when count is 0. */
int rc_constraints_pick(const rc_constraints_t *k, const rc_history_t *h,
                        const uint16_t *allowed, size_t count, int preferred);

/* Non-zero when the sequence seq[0..len-1] after history `h` is admitted at
 * every step (allowed[d] and count[d] the lists of its steps). */
int rc_constraints_sequence_ok(const rc_constraints_t *k, const rc_history_t *h,
                               const uint16_t *seq, size_t len, const uint16_t *const *allowed,
                               const size_t *count);

/* Make seq[0..len-1] admitted: every step that is not takes
 * rc_constraints_pick(..., seq[d]). Returns the number of steps changed. */
size_t rc_constraints_repair(const rc_constraints_t *k, const rc_history_t *h, uint16_t *seq,
                             size_t len, const uint16_t *const *allowed, const size_t *count);

#endif
