#include "reconf/greedy.h"

#include <assert.h>
#include <math.h>
#include <stdint.h>


double rc_greedy_added_degradation(const rc_system_t *sys, const rc_particles_t *before,
                                   const rc_particles_t *after) {
  assert(sys != NULL && before != NULL && after != NULL && before->count == after->count);
  double added = 0.0;
  for (size_t u = 0; u < sys->units; u++) {
    const rc_kind_t *kind = rc_system_unit_kind(sys, u);
    for (size_t k = 0; kind->wear_range != NULL && k < kind->states; k++) {
      double fresh = 0.0, failed = 1.0;
      if (!kind->wear_range(&sys->unit[u].model, k, &fresh, &failed)) {
        continue; /* not a measure of wear */
      }
      const size_t d = sys->unit[u].state_dim + k;
      const double delta = rc_particles_state_mean(after, d) - rc_particles_state_mean(before, d);
      added += delta / (failed - fresh); /* wear is linear in the state (kind.h) */
    }
  }
  return added;
}

rc_status_t rc_greedy_choose(rc_powerchain_t *pc, const rc_particles_t *set,
                             const rc_demand_t *demand, size_t step, rc_particles_t *scratch,
                             int *chosen, double *risk) {
  return rc_greedy_choose_admitted(pc, set, demand, step, NULL, scratch, chosen, risk);
}

rc_status_t rc_greedy_choose_admitted(rc_powerchain_t *pc, const rc_particles_t *set,
                                      const rc_demand_t *demand, size_t step,
                                      const rc_history_t *history, rc_particles_t *scratch,
                                      int *chosen, double *risk) {
  if (pc == NULL || set == NULL || demand == NULL || scratch == NULL || chosen == NULL) {
    return RC_E_INVALID_ARG;
  }
  const rc_system_t *sys = rc_powerchain_system(pc);
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  size_t count = rc_system_allowed_list(sys, step, allowed);
  const rc_constraints_t *cons = rc_powerchain_constraints(pc);
  if (cons != NULL && history != NULL) {
    count = rc_constraints_filter(cons, history, allowed, count, allowed);
  }
  double best_risk = INFINITY;
  double best_added = INFINITY;
  int best = -1;
  for (size_t k = 0; k < count; k++) {
    const size_t c = allowed[k];
    rc_status_t st = rc_powerchain_transition(pc, set, scratch, c, demand);
    if (st != RC_OK) {
      return st;
    }
    double r = rc_powerchain_risk(sys, scratch, c, demand);
    double added = rc_greedy_added_degradation(sys, set, scratch);
    if (r < best_risk - 1e-12 || (fabs(r - best_risk) <= 1e-12 && added < best_added)) {
      best_risk = r < best_risk ? r : best_risk;
      best_added = added;
      best = (int)c;
    }
  }
  if (best < 0) { /* nothing allowed at this step: the mission cannot be met */
    best_risk = 1.0;
  }
  *chosen = best;
  if (risk != NULL) {
    *risk = best_risk;
  }
  return RC_OK;
}
