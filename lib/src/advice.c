/* Mission advice (reconf/advice.h, docs/advice.md). A search:
 * 1. replays the plan on every root particle under the mission as it
 *    stands; nothing more when it already reaches min_success;
 * 2. greedy moves: each lowers one remaining step by 1, 2, 4 or 8 speed
 *    steps (within the floor, the distance bound and, with a delay, the
 *    appended-step bound); the move whose replay gains most success per
 *    metre is taken, until the threshold is reached or no move gains;
 * 3. plans the advised mission once with the caller's planner (the
 *    caller's seed) and keeps the better of that plan and the incumbent
 *    (the incumbent when the planner has no answer before its deadline);
 * 4. undoes speed steps, latest step first, while the kept plan's replay
 *    still reaches the threshold (the greedy moves overshoot by up to 8
 *    speed steps, and the new plan may need less).
 * Every success figure is an exact replay with the power chain (CVODE) on
 * the whole root set; the plan reported is the one replayed. All memory is
 * reserved at create. */

#include "reconf/advice.h"

#include "reconf/clock.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/powerchain.h"

#define EPS_M 1e-6      /* metres: slack on the distance bound against rounding */
#define EPS_RATE 1e-15  /* success per metre: rates closer than this tie */

struct rc_advisor {
  rc_advice_config_t cfg;
  rc_system_t sys;
  rc_vessel_params_t vessel;
  size_t n;
  rc_powerchain_t *pc;
  void *set_mem;
  rc_particles_t set;
  unsigned char *ever; /* per particle: short on some replayed step */
  rc_mission_t trial;  /* the candidate mission of the move being tried */
  int actions[RC_MAX_STEPS];
  uint64_t replays;
};

/* The search's state: the lowered profile and what it is worth. */
typedef struct {
  double low_mps[RC_MAX_STEPS]; /* lowering of each step of the request's mission */
  double lowered_m;
  unsigned added;               /* steps appended */
  double success;               /* the incumbent's replay under this profile */
} profile_t;

void rc_advice_config_default(rc_advice_config_t *cfg) {
  assert(cfg != NULL);
  *cfg = (rc_advice_config_t){
      .min_success = 0.0,
      .max_loss_m = 0.0,
      .max_added_steps = 0,
      .added_speed_mps = 0.0,
      .speed_step_mps = RC_ADVICE_DEFAULT_SPEED_STEP_MPS,
      .min_speed_mps = 0.0,
      .step_s = RC_ADVICE_DEFAULT_STEP_S,
      .max_moves = RC_ADVICE_DEFAULT_MAX_MOVES,
  };
}

/* The largest value a step of the advised missions may take. */
static double value_max(const rc_advice_config_t *cfg) {
  return cfg->form == RC_MISSION_DEMANDS ? RC_MAX_DEMAND : RC_MAX_SPEED_MPS;
}

rc_status_t rc_advice_config_check(const rc_advice_config_t *cfg, const char **why) {
  const char *problem = NULL;
  if (cfg == NULL) {
    problem = "no configuration";
  } else if (!(cfg->min_success >= 0.0 && cfg->min_success <= 1.0)) {
    problem = "min success must be in [0, 1]";
  } else if (!(cfg->max_loss_m >= 0.0 && cfg->max_loss_m <= 1e12)) {
    problem = "max distance loss must be 0..1e12 m";
  } else if (cfg->max_added_steps > RC_MAX_STEPS) {
    problem = "max added steps must be 0..64";
  } else if (cfg->form != RC_MISSION_SPEEDS && cfg->form != RC_MISSION_DEMANDS) {
    problem = "the mission form must be speeds or demands";
  } else if (!(cfg->added_speed_mps >= 0.0 && cfg->added_speed_mps <= value_max(cfg))) {
    problem = cfg->form ? "added-step demand must be 0..1e9" : "added-step speed must be 0..50 m/s";
  } else if (!(cfg->speed_step_mps > 0.0 && cfg->speed_step_mps <= value_max(cfg))) {
    problem = cfg->form ? "demand step must be in (0, 1e9]" : "speed step must be in (0, 50] m/s";
  } else if (!(cfg->min_speed_mps >= 0.0 && cfg->min_speed_mps <= value_max(cfg))) {
    problem = cfg->form ? "minimum demand must be 0..1e9" : "minimum speed must be 0..50 m/s";
  } else if (!(cfg->step_s > 0.0 && cfg->step_s <= 1e7)) {
    problem = "step duration must be in (0, 1e7] s";
  } else if (cfg->max_moves == 0 || cfg->max_moves > RC_ADVICE_MAX_MOVES) {
    problem = "max moves must be 1..10000";
  }
  if (why != NULL) {
    *why = problem;
  }
  return problem ? RC_E_INVALID_ARG : RC_OK;
}

rc_advisor_t *rc_advisor_create(const rc_advice_config_t *cfg, const rc_system_t *sys,
                                const rc_vessel_params_t *vessel, size_t particles,
                                rc_status_t *status) {
  rc_status_t st = RC_E_INVALID_ARG;
  rc_advisor_t *adv = NULL;
  if (rc_advice_config_check(cfg, NULL) != RC_OK || sys == NULL || vessel == NULL ||
      particles == 0 || particles > RC_MAX_PARTICLES) {
    goto fail;
  }
  st = RC_E_NO_MEMORY;
  adv = calloc(1, sizeof *adv);
  if (adv == NULL) {
    goto fail;
  }
  adv->cfg = *cfg;
  adv->sys = *sys;
  adv->vessel = *vessel;
  adv->n = particles;
  const size_t bytes = rc_particles_bytes(sys, particles);
  adv->set_mem = malloc(bytes);
  adv->ever = malloc(particles);
  adv->pc = rc_powerchain_create(sys, particles);
  if (adv->set_mem == NULL || adv->ever == NULL || adv->pc == NULL ||
      rc_particles_init(&adv->set, sys, particles, adv->set_mem, bytes) != RC_OK) {
    goto fail;
  }
  if (status != NULL) {
    *status = RC_OK;
  }
  return adv;
fail:
  rc_advisor_destroy(adv);
  if (status != NULL) {
    *status = st;
  }
  return NULL;
}

void rc_advisor_destroy(rc_advisor_t *adv) {
  if (adv == NULL) {
    return;
  }
  rc_powerchain_destroy(adv->pc);
  free(adv->set_mem);
  free(adv->ever);
  free(adv);
}

const rc_advice_config_t *rc_advisor_config(const rc_advisor_t *adv) {
  return adv ? &adv->cfg : NULL;
}

rc_status_t rc_advisor_set_max_loss(rc_advisor_t *adv, double max_loss_m) {
  if (adv == NULL || !(max_loss_m >= 0.0 && max_loss_m <= 1e12)) {
    return RC_E_INVALID_ARG;
  }
  adv->cfg.max_loss_m = max_loss_m;
  return RC_OK;
}

double rc_advice_distance_m(const rc_mission_t *mission, size_t from, double step_s) {
  double d = 0.0;
  for (size_t t = from; mission != NULL && t < mission->steps; t++) {
    d += mission->speed_mps[t] * step_s;
  }
  return d;
}

/* Replay `actions` (one per step from `step`; -1: no configuration, every
 * particle short) on the root under `mission`: the success (weighted
 * fraction never short), and the step risks into risk[] when not NULL. */
static rc_status_t replay(rc_advisor_t *adv, const rc_particles_t *root,
                          const rc_mission_t *mission, size_t step, const int *actions,
                          double *risk, double *success) {
  rc_status_t st = rc_particles_copy(&adv->set, root);
  if (st != RC_OK) {
    return st;
  }
  assert(adv->set.count == adv->n);
  memset(adv->ever, 0, adv->n);
  double lost = 0.0;
  for (size_t t = step; t < mission->steps; t++) {
    const int a = actions[t - step];
    double step_risk = 0.0;
    if (a >= 0) {
      st = rc_powerchain_transition(adv->pc, &adv->set, &adv->set, (size_t)a,
                                    &mission->demand[t]);
      if (st != RC_OK) {
        return st;
      }
    }
    for (size_t i = 0; i < adv->n; i++) {
      const int s =
          a < 0 || rc_powerchain_is_short(&adv->sys, &adv->set, i, (size_t)a, &mission->demand[t]);
      step_risk += s ? adv->set.weight[i] : 0.0;
      lost += s && !adv->ever[i] ? adv->set.weight[i] : 0.0;
      adv->ever[i] |= (unsigned char)s;
    }
    if (risk != NULL) {
      risk[t - step] = step_risk;
    }
  }
  adv->replays++;
  *success = 1.0 - lost;
  return RC_OK;
}

/* The lowest speed of the request's remaining steps (the appended steps'
 * default speed: the lightest day the mission already asks for). */
static double lowest_speed(const rc_mission_t *m, size_t step) {
  double v = m->speed_mps[step];
  for (size_t t = step + 1; t < m->steps; t++) {
    v = m->speed_mps[t] < v ? m->speed_mps[t] : v;
  }
  return v;
}

/* The mission of profile `p` on the request's mission into `out` (and the
 * speeds into speed[]), with the steps a delay appends to sail p->lowered_m
 * again: whole steps at the added speed, the last one slower to match.
 * RC_E_CAPACITY when that needs more steps than allowed. */
static rc_status_t compose(const rc_advisor_t *adv, const rc_advice_request_t *req,
                           profile_t *p, double *speed, rc_mission_t *out) {
  const rc_mission_t *m = req->mission;
  size_t steps = m->steps;
  for (size_t t = 0; t < m->steps; t++) {
    speed[t] = m->speed_mps[t] - p->low_mps[t];
    speed[t] = speed[t] < 0.0 ? 0.0 : speed[t];
  }
  p->added = 0;
  if (adv->cfg.max_added_steps > 0 && p->lowered_m > EPS_M) {
    const double v = adv->cfg.added_speed_mps > 0.0 ? adv->cfg.added_speed_mps
                                                     : lowest_speed(m, req->step);
    const double per_step_m = v * adv->cfg.step_s;
    double left_m = p->lowered_m;
    while (left_m > EPS_M) {
      if (per_step_m <= 0.0 || steps == RC_MAX_STEPS ||
          req->added_steps + p->added >= adv->cfg.max_added_steps) {
        return RC_E_CAPACITY;
      }
      const double d = left_m < per_step_m ? left_m : per_step_m;
      speed[steps++] = d / adv->cfg.step_s;
      p->added++;
      left_m -= d;
    }
  }
  return rc_mission_build_form(out, adv->cfg.form, &adv->vessel, &adv->sys, speed, steps);
}

/* The incumbent's actions on a mission of `steps` steps: its plan, then the
 * system's fallback on steps it does not cover (appended ones). */
static void extend_actions(rc_advisor_t *adv, const rc_plan_t *plan, size_t step, size_t steps) {
  for (size_t t = step; t < steps; t++) {
    const size_t k = t - step;
    adv->actions[k] = k < plan->steps ? plan->plan[k] : rc_system_fallback(&adv->sys, t);
  }
}

/* The incumbent's replay under profile `p` (p->success, p->added). */
static rc_status_t evaluate(rc_advisor_t *adv, const rc_advice_request_t *req,
                            const rc_plan_t *incumbent, profile_t *p) {
  double speed[RC_MAX_STEPS];
  rc_status_t st = compose(adv, req, p, speed, &adv->trial);
  if (st != RC_OK) {
    return st;
  }
  extend_actions(adv, incumbent, req->step, adv->trial.steps);
  return replay(adv, req->root, &adv->trial, req->step, adv->actions, NULL, &p->success);
}

/* Is lowering step k by `d` (m/s) the better move than the best so far?
 * More success per metre; ties: a step already changed (fewer steps
 * changed), then the smaller move, then the earlier step (the loop order). */
static int better_move(double rate, int changed, double best_rate, int best_changed) {
  if (rate > best_rate + EPS_RATE) {
    return 1;
  }
  return rate > best_rate - EPS_RATE && changed && !best_changed;
}

/* One greedy move on `p` (updated in place); *moved = 0 when none gains. */
static rc_status_t greedy_move(rc_advisor_t *adv, const rc_advice_request_t *req,
                               const rc_plan_t *incumbent, profile_t *p, int *moved) {
  const rc_advice_config_t *c = &adv->cfg;
  profile_t best = *p, trial;
  double best_rate = 0.0;
  int best_changed = 0;
  *moved = 0;
  for (size_t k = req->step; k < req->mission->steps; k++) {
    for (unsigned j = 0; j < RC_ADVICE_MOVE_SIZES; j++) {
      const double d = c->speed_step_mps * (double)(1u << j);
      const double dist = d * c->step_s;
      if (req->mission->speed_mps[k] - p->low_mps[k] - d < c->min_speed_mps - 1e-12 ||
          req->given_up_m + p->lowered_m + dist > c->max_loss_m + EPS_M) {
        break; /* larger moves break the same bound */
      }
      trial = *p;
      trial.low_mps[k] += d;
      trial.lowered_m += dist;
      rc_status_t st = evaluate(adv, req, incumbent, &trial);
      if (st == RC_E_CAPACITY) {
        break; /* the delay would need more steps */
      }
      if (st != RC_OK) {
        return st;
      }
      const double rate = (trial.success - p->success) / dist;
      const int changed = p->low_mps[k] > 0.0;
      if (trial.success > p->success && better_move(rate, changed, best_rate, best_changed)) {
        best = trial;
        best_rate = rate;
        best_changed = changed;
        *moved = 1;
      }
    }
  }
  *p = best;
  return RC_OK;
}

/* Step 4: give back speed steps, latest step first, while the threshold
 * holds under `incumbent`. */
static rc_status_t trim(rc_advisor_t *adv, const rc_advice_request_t *req,
                        const rc_plan_t *incumbent, profile_t *p) {
  const rc_advice_config_t *c = &adv->cfg;
  for (size_t k = req->mission->steps; k-- > req->step;) {
    while (p->low_mps[k] > c->speed_step_mps / 2.0) {
      profile_t trial = *p;
      trial.low_mps[k] -= c->speed_step_mps;
      trial.low_mps[k] = trial.low_mps[k] < c->speed_step_mps / 2.0 ? 0.0 : trial.low_mps[k];
      trial.lowered_m -= (p->low_mps[k] - trial.low_mps[k]) * c->step_s;
      rc_status_t st = evaluate(adv, req, incumbent, &trial);
      if (st != RC_OK) {
        return st;
      }
      if (trial.success < c->min_success) {
        break;
      }
      *p = trial;
    }
  }
  return evaluate(adv, req, incumbent, p);
}

/* The advised plan: `incumbent`'s actions under profile `p`, replayed. */
static rc_status_t finish(rc_advisor_t *adv, const rc_advice_request_t *req,
                          const rc_plan_t *incumbent, profile_t *p, rc_advice_t *out) {
  rc_mission_t *m = &adv->trial;
  rc_status_t st = compose(adv, req, p, out->speed_mps, m);
  if (st != RC_OK) {
    return st;
  }
  extend_actions(adv, incumbent, req->step, m->steps);
  out->plan = *incumbent;
  out->plan.steps = m->steps - req->step;
  for (size_t k = 0; k < out->plan.steps; k++) {
    out->plan.plan[k] = adv->actions[k];
  }
  out->plan.chosen = adv->actions[0];
  st = replay(adv, req->root, m, req->step, adv->actions, out->plan.predicted_risk,
              &out->plan.predicted_success);
  if (st != RC_OK) {
    return st;
  }
  out->plan.predicted_summed_risk = 0.0;
  out->changed_steps = 0;
  for (size_t k = 0; k < out->plan.steps; k++) {
    out->plan.predicted_summed_risk += out->plan.predicted_risk[k];
  }
  for (size_t t = req->step; t < req->mission->steps; t++) {
    out->changed_steps += p->low_mps[t] > 0.0;
  }
  out->steps = m->steps;
  out->success = out->plan.predicted_success;
  out->reached = out->success >= adv->cfg.min_success;
  out->lowered_m = p->lowered_m;
  out->added_steps = p->added;
  out->given_up_m = adv->cfg.max_added_steps > 0 ? 0.0 : p->lowered_m;
  return RC_OK;
}

static int request_ok(const rc_advisor_t *adv, const rc_advice_request_t *req) {
  return req->root != NULL && req->mission != NULL && req->plan != NULL &&
         req->mission->form == adv->cfg.form &&
         req->root->count == adv->n && req->step < req->mission->steps &&
         req->plan->steps == req->mission->steps - req->step && isfinite(req->given_up_m) &&
         req->given_up_m >= 0.0;
}

rc_status_t rc_advice_seek(rc_advisor_t *adv, rc_parallel_t *planner,
                           const rc_advice_request_t *req, rc_advice_t *out) {
  if (adv == NULL || planner == NULL || req == NULL || out == NULL || !request_ok(adv, req)) {
    return RC_E_INVALID_ARG;
  }
  const double start = rc_clock_now_s(NULL);
  memset(out, 0, sizeof *out);
  out->step = req->step;
  out->success_before = req->plan->predicted_success;
  if (!(adv->cfg.min_success > 0.0) || req->plan->predicted_success >= adv->cfg.min_success) {
    return RC_OK;
  }
  out->sought = 1;
  adv->replays = 0;
  profile_t p = {0};
  const rc_plan_t *incumbent = req->plan;
  rc_status_t st = evaluate(adv, req, incumbent, &p);
  for (unsigned move = 0; st == RC_OK && p.success < adv->cfg.min_success &&
                          move < adv->cfg.max_moves;
       move++) {
    int moved = 0;
    st = greedy_move(adv, req, incumbent, &p, &moved);
    out->moves += (unsigned)moved;
    if (!moved) {
      break;
    }
  }
  static_assert(sizeof out->speed_mps == sizeof adv->trial.speed_mps, "profile sizes");
  rc_mission_t advised;
  double speed[RC_MAX_STEPS];
  rc_plan_t replanned;
  rc_rng_t rng;
  rc_rng_seed(&rng, req->seed);
  st = st == RC_OK ? compose(adv, req, &p, speed, &advised) : st;
  int replanned_ok = 0;
  if (st == RC_OK && req->history != NULL) { /* the history holds for one plan only */
    st = rc_parallel_set_history(planner, req->history);
  }
  if (st == RC_OK) {
    st = rc_parallel_plan(planner, req->root, &advised, req->step, req->previous, &rng,
                          &replanned);
    replanned_ok = st == RC_OK;
    if (st == RC_E_DEADLINE || st == RC_E_CANCELLED) {
      st = RC_OK; /* no plan in time: the incumbent stays the advised plan */
    }
  }
  if (replanned_ok) {
    profile_t q = p;
    st = evaluate(adv, req, &replanned, &q);
    if (st == RC_OK && q.success > p.success) {
      incumbent = &replanned; /* the planner found a better plan for the advised mission */
      p = q;
    }
  }
  if (st == RC_OK && p.success >= adv->cfg.min_success) {
    st = trim(adv, req, incumbent, &p);
  }
  st = st == RC_OK ? finish(adv, req, incumbent, &p, out) : st;
  out->replays = adv->replays;
  out->seconds = rc_clock_now_s(NULL) - start;
  return st;
}

rc_status_t rc_advice_mission(const rc_advisor_t *adv, const rc_advice_t *advice,
                              rc_mission_t *out) {
  if (adv == NULL || advice == NULL || out == NULL || !advice->sought) {
    return RC_E_INVALID_ARG;
  }
  return rc_mission_build_form(out, adv->cfg.form, &adv->vessel, &adv->sys, advice->speed_mps,
                               advice->steps);
}
