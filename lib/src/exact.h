/* The exact solution of a small remaining problem (docs/planner.md, "Small
 * problems solved exactly"): when the remaining steps allow few enough
 * configuration sequences, every one of them is evaluated on all particles
 * by a depth-first walk of the whole tree with branch and bound, and the
 * best is the answer. Every transition is deterministic given the root
 * particles, so this is the optimum the search only approaches. A child
 * shares its parent's states of every group the configuration does not
 * change, as everywhere in the planner: a group's states after a sequence
 * depend only on its own subsets along it. Private to the planner. */
#ifndef RECONF_EXACT_H
#define RECONF_EXACT_H

#include <stddef.h>
#include <stdint.h>

#include "explain.h"
#include "improve.h"
#include "reconf/arena.h"
#include "reconf/model.h"

/* Deepest remaining mission the solver holds (its states are carved per
 * depth): 2^12 = 4,096 sequences is the default bound with two choices a
 * step, the fewest a step that leaves anything to decide can have. */
#define RC_EXACT_MAX_DEPTH 12

typedef struct {
  uint64_t nodes;          /* children evaluated (each a step of every particle) */
  uint64_t leaves;         /* whole sequences evaluated to the mission's end */
  uint64_t pruned;         /* children not descended: they could not beat the best */
  uint64_t group_steps;    /* group steps computed */
  uint64_t reused_groups;  /* group steps taken from the parent's sibling instead */
  uint64_t particle_steps; /* particle group steps (one group of one particle stepped once) */
  int complete;            /* 1: the walk ended (the answer is optimal); 0: the deadline or
                              cancel stopped it, and the answer is the best found */
} rc_exact_stats_t;

typedef struct rc_exact rc_exact_t;

/* Bytes rc_exact_create needs for `model` (its particle count). */
size_t rc_exact_bytes(const rc_model_t *model);

/* Carve it from `arena`; NULL when it does not fit. */
rc_exact_t *rc_exact_create(const rc_model_t *model, rc_arena_t *arena);

/* The number of configuration sequences `prob` allows without its
 * constraints (an upper bound with them), saturated at UINT64_MAX. */
uint64_t rc_exact_sequences(const rc_improve_problem_t *prob);

/* Whether the solver can take `prob`: at most RC_EXACT_MAX_DEPTH steps, at
 * most `max_sequences` sequences and, when `max_nodes` is not 0, a whole
 * tree of at most that many nodes. Without constraints the counts are the
 * products of the steps' allowed configurations; with them, when those
 * exceed the caps, the sequences the rules admit are counted (a depth-first
 * count that stops at the caps, in `ex`'s scratch; with `ex` NULL, only
 * the products are used). */
int rc_exact_applies(rc_exact_t *ex, const rc_improve_problem_t *prob, uint64_t max_sequences,
                     uint64_t max_nodes);

/* The best sequence of `prob` into actions[0..horizon-1] and its return
 * into *ret (minus the objective's losses and change penalties). On entry
 * they hold an incumbent (*ret = -INFINITY for none); it is replaced only
 * by a strictly better sequence, so among equal returns the incumbent, then
 * the first in index order, wins. With `explain` (may be NULL) the best
 * sequence of every first configuration is offered to it, exact: the bound
 * is then each first configuration's own best. Stops at the problem's
 * deadline or cancel with the best found (stats->complete 0). */
rc_status_t rc_exact_solve(rc_exact_t *ex, const rc_improve_problem_t *prob,
                           rc_explain_t *explain, uint16_t *actions, double *ret,
                           rc_exact_stats_t *stats);

#endif
