#include "reconf/greedy.h"

#include <assert.h>
#include <math.h>

double rc_greedy_added_degradation(const rc_propulsion_params_t *params,
                                   const rc_particles_t *before, const rc_particles_t *after) {
  assert(params != NULL && before != NULL && after != NULL && before->count == after->count);
  const double scale[RC_STATE_DIM] = {
      params->engine.max_leak_area_m2, params->engine.max_leak_area_m2,
      params->motor.failure_eccentricity, params->motor.failure_eccentricity};
  double added = 0.0;
  for (int d = 0; d < RC_STATE_DIM; d++) {
    double delta = rc_particles_state_mean(after, (rc_state_dim_t)d) -
                   rc_particles_state_mean(before, (rc_state_dim_t)d);
    added += delta / scale[d];
  }
  return added;
}

rc_status_t rc_greedy_choose(rc_propulsion_t *prop, const rc_particles_t *set,
                             const rc_demand_t *demand, rc_particles_t *scratch,
                             rc_configuration_t *chosen, double *risk) {
  if (prop == NULL || set == NULL || demand == NULL || scratch == NULL || chosen == NULL) {
    return RC_E_INVALID_ARG;
  }
  const rc_propulsion_params_t *params = rc_propulsion_params(prop);
  double best_risk = INFINITY;
  double best_added = INFINITY;
  int best = -1;
  for (int i = 0; i < RC_CONFIGURATIONS; i++) {
    rc_configuration_t cfg = rc_configuration_at(i);
    rc_status_t st = rc_propulsion_transition(prop, set, scratch, cfg, demand);
    if (st != RC_OK) {
      return st;
    }
    double r = rc_propulsion_risk(params, scratch, cfg, demand);
    double added = rc_greedy_added_degradation(params, set, scratch);
    if (r < best_risk - 1e-12 || (fabs(r - best_risk) <= 1e-12 && added < best_added)) {
      best_risk = r < best_risk ? r : best_risk;
      best_added = added;
      best = i;
    }
  }
  assert(best >= 0);
  *chosen = rc_configuration_at(best);
  if (risk != NULL) {
    *risk = best_risk;
  }
  return RC_OK;
}
