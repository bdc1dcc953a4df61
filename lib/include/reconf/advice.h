/* Mission advice (docs/advice.md): when the best plan's probability of
 * finishing the mission is below a threshold, the least change to the rest
 * of the mission that reaches it: lower speeds on chosen steps, within a
 * bound on the distance given up, and, with an arrival delay allowed, steps
 * appended to sail that distance later. The search replays plans exactly on
 * the root's particles (the power chain, CVODE) and plans the advised
 * profile once with the caller's planner; all its memory is reserved at
 * create, a search allocates nothing. */
#ifndef RECONF_ADVICE_H
#define RECONF_ADVICE_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/mission.h"
#include "reconf/parallel.h"
#include "reconf/particles.h"
#include "reconf/planner.h"
#include "reconf/status.h"
#include "reconf/system.h"
#include "reconf/vessel.h"

/* Defaults (docs/advice.md says why). */
#define RC_ADVICE_DEFAULT_SPEED_STEP_MPS 0.1 /* one move lowers one step by this */
#define RC_ADVICE_DEFAULT_STEP_S 12600.0     /* sailing time per step: the reference's 3.5 h */
#define RC_ADVICE_DEFAULT_MAX_MOVES 200u     /* accepted moves per search */
#define RC_ADVICE_MAX_MOVES 10000u
#define RC_ADVICE_MOVE_SIZES 4 /* a move lowers a step by 1, 2, 4 or 8 speed steps */

typedef struct {
  double min_success;       /* seek advice when the plan's success is below this, (0, 1];
                               0 = off (no advice is sought) */
  double max_loss_m;        /* the distance the whole mission may give up, metres, >= 0 */
  unsigned max_added_steps; /* 0: the distance is given up; >0: an arrival delay: steps
                               appended after the last to sail it, at most this many over
                               the mission */
  double added_speed_mps;   /* speed of appended steps; 0 = the lowest remaining speed */
  double speed_step_mps;    /* the smallest speed change, > 0 */
  double min_speed_mps;     /* no step is lowered below this, >= 0 */
  double step_s;            /* sailing time per step: distance = speed x step_s */
  unsigned max_moves;       /* accepted moves per search, 1..RC_ADVICE_MAX_MOVES */
  /* The missions it advises on (mission.h). With RC_MISSION_DEMANDS every
   * "speed" above is stage 0's demand (in its unit, limits 0 ..
   * RC_MAX_DEMAND) and every "distance" that demand times step_s (the
   * amount delivered: a volume pumped, an energy); the default (0) is
   * speeds. */
  rc_mission_form_t form;
} rc_advice_config_t;

/* Off (min_success 0), 0 m, no delay, the defaults above, floor 0 m/s. */
void rc_advice_config_default(rc_advice_config_t *cfg);

/* Check a configuration; on error *why (if not NULL) names the problem. */
rc_status_t rc_advice_config_check(const rc_advice_config_t *cfg, const char **why);

typedef struct rc_advisor rc_advisor_t;

/* An advisor for root sets of `particles` particles of `sys` (copied) with
 * the vessel `vessel` (copied: speeds are turned into demand with it): one
 * power-chain workspace and the replay sets. NULL on failure with *status
 * (if not NULL) RC_E_INVALID_ARG (bad config or count) or RC_E_NO_MEMORY. */
rc_advisor_t *rc_advisor_create(const rc_advice_config_t *cfg, const rc_system_t *sys,
                                const rc_vessel_params_t *vessel, size_t particles,
                                rc_status_t *status);

/* NULL is accepted. */
void rc_advisor_destroy(rc_advisor_t *adv);

const rc_advice_config_t *rc_advisor_config(const rc_advisor_t *adv);

/* Change the distance bound (metres, 0..1e12; a bound given as a fraction
 * of a mission's distance changes with the mission). RC_E_INVALID_ARG for
 * a bad value (the bound stays). */
rc_status_t rc_advisor_set_max_loss(rc_advisor_t *adv, double max_loss_m);

/* What a search is asked. */
typedef struct {
  const rc_particles_t *root;   /* the estimate at the start of `step` */
  const rc_mission_t *mission;  /* the mission as it stands (earlier advice included) */
  size_t step;                  /* 0-based, the step being decided */
  int previous;                 /* configuration of the step before, -1 none */
  const rc_plan_t *plan;        /* the planner's plan for `mission` from `step` */
  uint64_t seed;                /* the advised plan's search draws from a generator seeded so */
  double given_up_m;            /* distance earlier accepted advice already moved or gave up */
  unsigned added_steps;         /* steps earlier accepted advice appended */
  const rc_history_t *history;  /* the configurations applied before `step`, for a system
                                   with reconfiguration constraints (constraints.h); NULL:
                                   only `previous` is known. The advised plan keeps to them */
} rc_advice_request_t;

/* The advice. */
typedef struct {
  int sought;                   /* 1: the plan's success was below min_success */
  int reached;                  /* 1: the advised plan reaches min_success */
  size_t step;                  /* the request's step */
  size_t steps;                 /* steps of the advised mission (appended ones included) */
  double speed_mps[RC_MAX_STEPS]; /* the advised profile, whole mission (steps before
                                     `step` as they were) */
  double success_before;        /* the request's plan's success */
  double success;               /* the advised plan's, replayed on every root particle */
  double lowered_m;             /* distance taken off the remaining steps, metres */
  double given_up_m;            /* of it, not sailed later (0 with a delay) */
  unsigned added_steps;         /* steps appended by this advice */
  unsigned changed_steps;       /* remaining steps whose speed was lowered */
  unsigned moves;               /* accepted moves */
  uint64_t replays;             /* exact replays the search ran */
  double seconds;               /* wall-clock time of the search, the final plan included */
  rc_plan_t plan;               /* the advised plan from `step` (predicted_* from its replay) */
} rc_advice_t;

/* Seek advice for `req`. When req->plan->predicted_success >= min_success
 * (or advice is off) *out has sought = 0 and nothing else is done.
 * Otherwise greedy moves (each lowering one remaining step by 1, 2, 4 or 8
 * speed steps, the one that gains most success per metre, within the
 * bounds) on exact replays of the incumbent plan until it reaches
 * min_success, then one plan of the advised mission with `planner` (the
 * better of its plan and the incumbent is kept), then moves undone while
 * the threshold still holds. Errors: RC_E_INVALID_ARG (NULL, sizes, a step
 * outside the mission), the planner's and the transitions' errors. */
rc_status_t rc_advice_seek(rc_advisor_t *adv, rc_parallel_t *planner,
                           const rc_advice_request_t *req, rc_advice_t *out);

/* The mission of `advice` (its profile turned into demand): what a caller
 * that accepts it plans and sails from then on. */
rc_status_t rc_advice_mission(const rc_advisor_t *adv, const rc_advice_t *advice,
                              rc_mission_t *out);

/* The distance of steps [from, mission->steps) at `step_s` per step, metres. */
double rc_advice_distance_m(const rc_mission_t *mission, size_t from, double step_s);

#endif
