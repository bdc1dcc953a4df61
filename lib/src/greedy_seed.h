/* The greedy sequence through the model interface, on the full particle
 * set: each step, the allowed configuration with the least loss (the
 * objective's, plus the change penalty); among those within 1e-12, the
 * least added wear (the increase of every unit's mean state on the model's
 * wear scale, summed: the library's greedy baseline's measure), then the
 * lowest index. It gives the
 * planner a first exact incumbent that owes nothing to the rollout policy
 * (docs/planner.md). A group is stepped once per subset the step's allowed
 * configurations give it, not once per configuration. Private to the
 * planner. */
#ifndef RECONF_GREEDY_SEED_H
#define RECONF_GREEDY_SEED_H

#include <stddef.h>
#include <stdint.h>

#include "improve.h"
#include "reconf/arena.h"
#include "reconf/model.h"

typedef struct rc_greedy_seed rc_greedy_seed_t;

/* Bytes rc_greedy_seed_create needs for `model` (n particles). */
size_t rc_greedy_seed_bytes(const rc_model_t *model);

/* Carve it from `arena`; NULL when it does not fit. */
rc_greedy_seed_t *rc_greedy_seed_create(const rc_model_t *model, rc_arena_t *arena);

/* The greedy sequence for `prob` into actions[0..horizon-1], and its exact
 * return (minus losses and penalties) into *ret. RC_E_DEADLINE when the
 * problem's deadline passes first (checked every step). */
rc_status_t rc_greedy_seed_run(rc_greedy_seed_t *gs, const rc_improve_problem_t *prob,
                               uint16_t *actions, double *ret, uint64_t *group_steps);

/* The exact return of any sequence (the same measure), e.g. the fallback's;
 * RC_E_DEADLINE as above. */
rc_status_t rc_greedy_seed_replay(rc_greedy_seed_t *gs, const rc_improve_problem_t *prob,
                                  const uint16_t *actions, double *ret, uint64_t *group_steps);

#endif
