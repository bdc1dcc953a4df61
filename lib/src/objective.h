/* What one step of a plan costs under each objective (docs/planner.md,
 * "Objectives"), from the three shares of particle weight a step gives:
 * risk (short at the step), first (short for the first time) and lost
 * (short at this step or an earlier one). Every objective is a weighted sum
 * of them, so the search, the local search, the greedy seed and the replays
 * share one definition. Private to the planner. */
#ifndef RECONF_OBJECTIVE_H
#define RECONF_OBJECTIVE_H

#include <stddef.h>

#include "reconf/particles.h"
#include "reconf/planner.h"

typedef struct {
  double risk, first, lost;
} rc_loss_weights_t;

/* The per-step weights of `objective` for a plan of `horizon` steps from
 * `root` (its weights give the lexicographic objective's epsilon). */
rc_loss_weights_t rc_objective_weights(rc_objective_t objective, const rc_particles_t *root,
                                       size_t horizon);

/* The lexicographic objective's epsilon: the lightest particle's share of
 * the root's weight (1/n for equal weights); 0 for an empty set. */
double rc_objective_epsilon(const rc_particles_t *root);

static inline double rc_objective_step_loss(const rc_loss_weights_t *w, double risk,
                                            double first, double lost) {
  return w->risk * risk + w->first * first + w->lost * lost;
}

#endif
