/* Local search on a whole configuration sequence with exact replays on all
 * particles (docs/planner.md, "Improving the best sequence"). Given the
 * root particles every transition is deterministic, so a sequence has one
 * exact return and the planner's best sequence can be improved by trying
 * changes to it: one step to another allowed configuration, two steps'
 * configurations swapped, one group's subsets exchanged between two steps,
 * one configuration over a run of steps, one group's subsets at two
 * adjacent steps, or one group's subset replaced by another wherever it
 * comes from some step on. The states of every group at the start of every
 * step of the incumbent are kept; a trial steps only the groups whose
 * history it changes and reads the others' states (and shortfalls) from
 * the incumbent, and it stops as soon as it cannot beat the incumbent
 * (losses are never negative). Private to the planner. */
#ifndef RECONF_IMPROVE_H
#define RECONF_IMPROVE_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "objective.h"
#include "reconf/arena.h"
#include "reconf/mission.h"
#include "reconf/model.h"
#include "reconf/particles.h"
#include "reconf/planner.h"
#include "reconf/rng.h"
#include "reconf/status.h"

/* What to improve: the search's problem, and its answer so far. */
typedef struct {
  const rc_particles_t *root;
  const rc_mission_t *mission;
  size_t step0, horizon;
  const uint16_t *const *allowed; /* per depth */
  const size_t *allowed_count;    /* per depth */
  rc_objective_t objective;
  rc_loss_weights_t loss;     /* the objective's per-step weights (objective.h) */
  double change_penalty;
  int previous;
  double deadline_s;          /* seconds on `clock`; 0 = none */
  const rc_clock_t *clock;    /* the planner's clock (NULL: the monotonic one) */
  const atomic_int *cancel;   /* NULL or a flag that stops the search */
  unsigned kicks;             /* restarts of the local search from a kicked incumbent */
  unsigned min_kicks;         /* the first this many are bounded by the work before them
                                 (or kick_share's bound, if larger), not kick_share's */
  rc_rng_t *rng;              /* the kicks' draws; NULL = no kicks */
  double kick_share;          /* the kicks' work stops short of kick_share times work_before
                                 plus the first descent's; 0 = no such bound */
  uint64_t work_before;       /* particle group steps the caller spent before the improver */
  const rc_constraints_t *constraints; /* NULL: none; else every sequence keeps to them */
  const rc_history_t *history;         /* with constraints: the history before the first step */
  int skip_safe;              /* the model's group_safe bound holds for the root: a trial
                                 need not step a group it changed past the last depth where
                                 the group can fall short */
} rc_improve_problem_t;

typedef struct {
  uint64_t trials;      /* sequences tried */
  uint64_t skipped;     /* moves not tried: they change only groups never short */
  uint64_t improvements;
  uint64_t kicks;       /* restarts from a kicked incumbent */
  uint64_t kick_wins;   /* kicks whose descent beat the incumbent */
  uint64_t group_steps; /* group steps computed */
  uint64_t particle_steps; /* particle group steps (a group of one particle stepped once) */
  uint64_t kick_limit;     /* the kicks' work bound (UINT64_MAX: none) */
  uint64_t kick_work;      /* particle group steps of the kicks */
  double descent_seconds;  /* the first descent, on the monotonic clock (not the problem's:
                              these are diagnostics, and an injected clock counts reads) */
  double kick_seconds;     /* the kicks, the same way */
  int timed_out;           /* the deadline (not a cancel) ended the run: the planner's
                              stats.deadline_hit says so for the whole decision */
} rc_improve_stats_t;

typedef struct rc_improver rc_improver_t;

/* Bytes rc_improver_create needs for `model`'s sets (n particles). */
size_t rc_improver_bytes(const rc_model_t *model);

/* Carve an improver for `model` (all particles) from `arena`; NULL when it
 * does not fit. */
rc_improver_t *rc_improver_create(const rc_model_t *model, rc_arena_t *arena);

/* Give the improver a store of group states by group history (at most
 * max_bytes of `arena`, none if that is too little for one entry per
 * group). Its results are bit for bit those of stepping again; it only
 * saves the steps. */
void rc_improver_carve_recall(rc_improver_t *imp, rc_arena_t *arena, size_t max_bytes);

/* Improve actions[0..horizon-1], whose exact return is *ret (the planner's
 * return: minus the objective's losses and change penalties), in place,
 * until no move improves it, the deadline passes or cancel is set. */
rc_status_t rc_improver_run(rc_improver_t *imp, const rc_improve_problem_t *prob,
                            uint16_t *actions, double *ret, rc_improve_stats_t *stats);

#endif
