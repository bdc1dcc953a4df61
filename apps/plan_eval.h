/* The judge of plan quality (docs/suite.md): the exact summed risk of a
 * whole configuration sequence from a root particle set, a lower bound on
 * what any sequence can still achieve, and the prefix stack that beam
 * search, local search and branch and bound walk on. It uses the power
 * chain's transitions and shortfall checks, and nothing of the planner, so
 * a planner bug cannot hide in the numbers that grade it. */
#ifndef RECONF_PLAN_EVAL_H
#define RECONF_PLAN_EVAL_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/reconf.h"

typedef struct plan_eval plan_eval_t;

/* An evaluator for `mission` from its first step, with `root` (copied) as
 * the estimate at the start. NULL when memory or the CVODE set-up fails. */
plan_eval_t *plan_eval_create(const rc_system_t *sys, const rc_mission_t *mission,
                              const rc_particles_t *root);
void plan_eval_destroy(plan_eval_t *ev);

size_t plan_eval_steps(const plan_eval_t *ev);

/* The configurations allowed at step t (count returned, list in *list). */
size_t plan_eval_allowed(const plan_eval_t *ev, size_t t, const uint16_t **list);

/* Summed risk of seq[0..steps-1] (seq[t] allowed at t, or -1 exactly where
 * step t allows nothing: risk 1 there). Steps shared with the previous
 * sequence evaluated are not recomputed. When the running sum reaches
 * `cutoff` the replay stops there and *complete is 0 (then *value is that
 * partial sum, a lower bound of the whole). RC_E_INVALID_ARG for a
 * configuration not allowed. */
rc_status_t plan_eval_sequence(plan_eval_t *ev, const int *seq, double cutoff, double *value,
                               int *complete);

/* After a complete plan_eval_sequence of seq: the weight share of the
 * particles never short on it (*success) and the expected steps before
 * the first shortfall (*steps_met; the steps when none is short), from
 * the power chain's shortfall checks on the stack's states. */
void plan_eval_survival(const plan_eval_t *ev, const int *seq, double *success, double *steps_met);

/* Make seq[0..depth-1] the stack's prefix (recomputing what differs) and
 * return the summed risk of those steps in *cost. */
rc_status_t plan_eval_prefix(plan_eval_t *ev, const int *seq, size_t depth, double *cost);

/* A lower bound on the summed risk of steps depth..steps-1 after the
 * current prefix of length `depth`: the sum over those steps of the least
 * risk of any allowed configuration on the states at `depth`. Admissible
 * because no state ever decreases and a unit's capacity never increases
 * with its state (checked on every transition; see plan_eval_monotone). */
double plan_eval_bound(plan_eval_t *ev, size_t depth);

/* Zero if some transition so far made a state decrease: the bound is then
 * not proven admissible and no optimum may be claimed. */
int plan_eval_monotone(const plan_eval_t *ev);

/* Transitions computed so far (one per step replayed). */
uint64_t plan_eval_transitions(const plan_eval_t *ev);

/* The same bound for any set of states at the start of step `from`. */
double plan_eval_bound_set(plan_eval_t *ev, const rc_particles_t *set, size_t from);

/* One exact step of `in` into `out` under c (-1: nothing runs, risk 1) at
 * step t, with its risk; records whether any state decreased. */
rc_status_t plan_eval_step(plan_eval_t *ev, const rc_particles_t *in, rc_particles_t *out, int c,
                           size_t t, double *risk);

/* A particle set of the evaluator's size and dimensions, in memory from
 * malloc (eval_set_free gives it back). */
typedef struct {
  rc_particles_t p;
  void *mem;
} eval_set_t;
rc_status_t eval_set_new(const plan_eval_t *ev, eval_set_t *set);
rc_status_t eval_set_alloc(const rc_system_t *sys, size_t n, eval_set_t *set);
void eval_set_free(eval_set_t *set);

/* The baselines, as plans for the whole mission: the system's fallback (the
 * standard configuration where allowed, -1 where nothing is), and the
 * library's greedy rule (rc_greedy_choose) applied step by step to the
 * root set propagated by the judge. */
void plan_eval_standard(const plan_eval_t *ev, int *plan);
rc_status_t plan_eval_greedy(plan_eval_t *ev, int *plan);

/* The root set. */
const rc_particles_t *plan_eval_root(const plan_eval_t *ev);

#endif
