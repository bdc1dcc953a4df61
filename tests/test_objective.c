/* The objectives (objective.h, docs/planner.md "Objectives"): their names,
 * per-step weights and epsilon; every sequence's value from an independent
 * exhaustive replay with the power chain is the oracle for the planner's
 * exact returns and optima; the lexicographic objective never trades
 * success for time; and on a lost mission the time-to-shortfall plan lasts
 * longer than the summed-risk plan. */
#include "unit.h"

#include <math.h>

#include "objective.h"
#include "planner_fixture.h"

#define STANDARD(f) rc_system_standard(&(f)->scenario.system)
/* Every configuration sequence from `start` to the end, replayed on every
 * particle with the power chain by depth-first search: its summed shares of
 * weight short (risk), short for the first time (first) and short on that
 * step or before (lost). */
typedef struct {
  double risk, first, lost;
} shares_t;

#define MAX_SEQUENCES 6561 /* 9 configurations, 4 steps */

typedef struct {
  fixture_t *f;
  rc_particles_t level[RC_MAX_STEPS + 1];
  void *mem[RC_MAX_STEPS + 1];
  unsigned char ever[RC_MAX_STEPS + 1][PARTICLES];
  int path[RC_MAX_STEPS];
  size_t count;
  shares_t shares[MAX_SEQUENCES];
  int seq[MAX_SEQUENCES][RC_MAX_STEPS];
} oracle_t;

static void visit(oracle_t *o, size_t depth, size_t t, shares_t acc) {
  fixture_t *f = o->f;
  const rc_system_t *sys = &f->scenario.system;
  if (t >= f->mission.steps) {
    assert_true(o->count < MAX_SEQUENCES);
    o->shares[o->count] = acc;
    memcpy(o->seq[o->count], o->path, sizeof o->path);
    o->count++;
    return;
  }
  for (size_t a = 0; a < sys->configurations; a++) {
    if (!rc_system_allowed(sys, a, t)) {
      continue;
    }
    rc_particles_t *next = &o->level[depth + 1];
    assert_int_equal(
        rc_powerchain_transition(f->prop, &o->level[depth], next, a, &f->mission.demand[t]),
        RC_OK);
    double total = 0.0;
    shares_t step = {0.0, 0.0, 0.0};
    for (size_t i = 0; i < PARTICLES; i++) {
      const int s = rc_powerchain_is_short(sys, next, i, a, &f->mission.demand[t]);
      const int was = o->ever[depth][i];
      o->ever[depth + 1][i] = (unsigned char)(was || s);
      total += next->weight[i];
      step.risk += s ? next->weight[i] : 0.0;
      step.first += s && !was ? next->weight[i] : 0.0;
      step.lost += s || was ? next->weight[i] : 0.0;
    }
    o->path[depth] = (int)a;
    visit(o, depth + 1, t + 1,
          (shares_t){acc.risk + step.risk / total, acc.first + step.first / total,
                     acc.lost + step.lost / total});
  }
}

/* Fills o (calloc'd by the caller, freed with oracle_free). */
static void oracle_run(oracle_t *o, fixture_t *f, size_t start) {
  o->f = f;
  o->count = 0;
  const size_t bytes = rc_particles_bytes(&f->scenario.system, PARTICLES);
  for (size_t d = 0; d <= f->mission.steps - start; d++) {
    o->mem[d] = malloc(bytes);
    assert_int_equal(
        rc_particles_init(&o->level[d], &f->scenario.system, PARTICLES, o->mem[d], bytes), RC_OK);
  }
  assert_int_equal(rc_particles_copy(&o->level[0], &f->root), RC_OK);
  memset(o->ever[0], 0, PARTICLES);
  visit(o, 0, start, (shares_t){0.0, 0.0, 0.0});
}

static void oracle_free(oracle_t *o) {
  for (size_t d = 0; d <= RC_MAX_STEPS; d++) {
    free(o->mem[d]);
  }
  free(o);
}

/* The objective's value of shares over `horizon` steps, with `eps` the
 * lexicographic weight. */
static double value_of(rc_objective_t objective, shares_t s, size_t horizon, double eps) {
  switch (objective) {
  case RC_OBJECTIVE_MISSION_SUCCESS:
    return s.first;
  case RC_OBJECTIVE_TIME_TO_SHORTFALL:
    return s.lost / (double)horizon;
  case RC_OBJECTIVE_SUCCESS_THEN_TIME:
    return s.first + eps * s.lost / (double)horizon;
  case RC_OBJECTIVE_SUCCESS_THEN_STEPS:
    return s.first + eps * (s.lost + s.risk) / (2.0 * (double)horizon);
  default:
    return s.risk;
  }
}

/* The lightest particle's share, computed here. */
static double lightest_share(const rc_particles_t *set) {
  double total = 0.0, least = INFINITY;
  for (size_t i = 0; i < set->count; i++) {
    total += set->weight[i];
    least = set->weight[i] < least ? set->weight[i] : least;
  }
  return least / total;
}

/* Unequal weights: particle i weighs 1 + (i mod 7). */
static void unequal_weights(fixture_t *f) {
  for (size_t i = 0; i < PARTICLES; i++) {
    f->root.weight[i] = 1.0 + (double)(i % 7);
  }
}

/* A planner on all particles (rollouts on the tree's workspace) or with the
 * library's defaults (subsampled rollouts, local search), `iterations`. */
static rc_planner_t *planner_for(fixture_t *f, rc_objective_t objective, int defaults,
                                 uint64_t iterations, rc_model_t *roll_model,
                                 rc_powerchain_t **roll) {
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = iterations;
  cfg.objective = objective;
  *roll = NULL;
  *roll_model = f->model;
  if (!defaults) {
    cfg.rollout_particles = PARTICLES;
  } else {
    *roll = rc_powerchain_create(&f->scenario.system, cfg.rollout_particles);
    assert_non_null(*roll);
    *roll_model = rc_powerchain_model(*roll);
  }
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, roll_model, f->arena, f->arena_size, &st);
  assert_int_equal(st, RC_OK);
  return p;
}

static void plan_with(fixture_t *f, rc_objective_t objective, int defaults, uint64_t iterations,
                      size_t start, rc_plan_t *plan) {
  rc_model_t roll_model;
  rc_powerchain_t *roll;
  rc_planner_t *p = planner_for(f, objective, defaults, iterations, &roll_model, &roll);
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, start, STANDARD(f), &rng, plan),
                   RC_OK);
  rc_powerchain_destroy(roll);
}

/* The oracle's entry for plan->plan. */
static shares_t oracle_shares(const oracle_t *o, const rc_plan_t *plan, size_t horizon) {
  for (size_t k = 0; k < o->count; k++) {
    if (memcmp(o->seq[k], plan->plan, horizon * sizeof(int)) == 0) {
      return o->shares[k];
    }
  }
  fail_msg("the plan is not a sequence of allowed configurations");
  return (shares_t){0.0, 0.0, 0.0};
}

static double oracle_min(const oracle_t *o, rc_objective_t objective, size_t horizon, double eps) {
  double best = INFINITY;
  for (size_t k = 0; k < o->count; k++) {
    const double v = value_of(objective, o->shares[k], horizon, eps);
    best = v < best ? v : best;
  }
  return best;
}

static void test_names_round_trip(void **state) {
  (void)state;
  for (int i = 0; i < RC_OBJECTIVES; i++) {
    rc_objective_t o;
    const char *name = rc_objective_name((rc_objective_t)i);
    assert_non_null(name);
    assert_int_equal(rc_objective_parse(name, &o), RC_OK);
    assert_int_equal((int)o, i);
  }
  rc_objective_t o = RC_OBJECTIVE_SUMMED_RISK;
  assert_int_equal(rc_objective_parse("time-to-shortfall", &o), RC_OK);
  assert_int_equal(o, RC_OBJECTIVE_TIME_TO_SHORTFALL);
  assert_int_equal(rc_objective_parse("success-then-time", &o), RC_OK);
  assert_int_equal(o, RC_OBJECTIVE_SUCCESS_THEN_TIME);
  assert_int_equal(rc_objective_parse("lexicographic", &o), RC_E_NOT_FOUND);
  assert_int_equal(rc_objective_parse(NULL, &o), RC_E_INVALID_ARG);
  assert_null(rc_objective_name((rc_objective_t)RC_OBJECTIVES));
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  const char *problem = NULL;
  cfg.objective = RC_OBJECTIVE_SUCCESS_THEN_TIME;
  assert_int_equal(rc_planner_config_check(&cfg, &problem), RC_OK);
  cfg.objective = (rc_objective_t)RC_OBJECTIVES;
  assert_int_not_equal(rc_planner_config_check(&cfg, &problem), RC_OK);
}

static void test_weights_and_epsilon(void **state) {
  fixture_t *f = *state;
  assert_true(fabs(rc_objective_epsilon(&f->root) - 1.0 / PARTICLES) < 1e-15);
  const rc_loss_weights_t lex = rc_objective_weights(RC_OBJECTIVE_SUCCESS_THEN_TIME, &f->root, 4);
  assert_true(lex.risk == 0.0 && lex.first == 1.0);
  assert_true(fabs(lex.lost - 1.0 / (4.0 * PARTICLES)) < 1e-15);
  const rc_loss_weights_t steps = rc_objective_weights(RC_OBJECTIVE_SUCCESS_THEN_STEPS, &f->root, 4);
  assert_true(steps.first == 1.0 && steps.risk == steps.lost);
  assert_true(fabs(steps.lost - 1.0 / (8.0 * PARTICLES)) < 1e-15);
  const rc_loss_weights_t tts = rc_objective_weights(RC_OBJECTIVE_TIME_TO_SHORTFALL, &f->root, 4);
  assert_true(tts.risk == 0.0 && tts.first == 0.0 && tts.lost == 0.25);
  const rc_loss_weights_t sr = rc_objective_weights(RC_OBJECTIVE_SUMMED_RISK, &f->root, 4);
  assert_true(sr.risk == 1.0 && sr.first == 0.0 && sr.lost == 0.0);
  unequal_weights(f);
  /* weights 1..7 over 40 particles sum to 5 x 28 + 15 = 155; the lightest is 1 */
  assert_true(fabs(rc_objective_epsilon(&f->root) - 1.0 / 155.0) < 1e-15);
}

/* The edges: the lightest particle anywhere in the set, a set without
 * weight (epsilon 0: nothing to divide), a plan of no steps (no per-step
 * share), names out of range and parses without a destination. */
static void test_epsilon_and_weights_at_the_edges(void **state) {
  fixture_t *f = *state;
  for (size_t i = 0; i < PARTICLES; i++) {
    f->root.weight[i] = i == PARTICLES - 1 ? 0.5 : 2.0; /* the lightest comes last */
  }
  const double total = 2.0 * (PARTICLES - 1) + 0.5;
  assert_true(fabs(rc_objective_epsilon(&f->root) - 0.5 / total) < 1e-15);
  for (size_t i = 0; i < PARTICLES; i++) {
    f->root.weight[i] = 0.0;
  }
  assert_true(rc_objective_epsilon(&f->root) == 0.0);
  rc_particles_set_uniform_weights(&f->root);
  const rc_loss_weights_t none = rc_objective_weights(RC_OBJECTIVE_TIME_TO_SHORTFALL, &f->root, 0);
  assert_true(none.risk == 0.0 && none.first == 0.0 && none.lost == 0.0);
  assert_null(rc_objective_name((rc_objective_t)-1));
  assert_int_equal(rc_objective_parse("summed-risk", NULL), RC_E_INVALID_ARG);
}

/* With every particle in the rollouts, the search's return of its answer is
 * exactly minus the replayed loss, which is the oracle's value of that
 * sequence, and the answer is the oracle's optimum. */
static void check_exact_and_optimal(fixture_t *f, rc_objective_t objective, int defaults) {
  const size_t start = 13, horizon = f->mission.steps - start;
  advance_standard(f, start);
  oracle_t *o = calloc(1, sizeof *o);
  assert_non_null(o);
  oracle_run(o, f, start);
  const double eps = lightest_share(&f->root);
  static rc_plan_t plan;
  plan_with(f, objective, defaults, 3000, start, &plan);
  const shares_t s = oracle_shares(o, &plan, horizon);
  assert_true(fabs(plan.predicted_loss - value_of(objective, s, horizon, eps)) < 1e-12);
  assert_true(fabs(plan.search_return + plan.predicted_loss) < 1e-12);
  assert_true(fabs(plan.predicted_steps_met - ((double)horizon - s.lost)) < 1e-12);
  assert_true(fabs(plan.predicted_success - (1.0 - s.first)) < 1e-12);
  const double best = oracle_min(o, objective, horizon, eps);
  assert_true(best > 0.0); /* there is something to minimise */
  assert_true(fabs(plan.predicted_loss - best) < 1e-12);
  oracle_free(o);
}

static void test_summed_risk_exact_and_optimal(void **state) {
  check_exact_and_optimal(*state, RC_OBJECTIVE_SUMMED_RISK, 0);
}

static void test_mission_success_exact_and_optimal(void **state) {
  check_exact_and_optimal(*state, RC_OBJECTIVE_MISSION_SUCCESS, 0);
}

static void test_time_to_shortfall_exact_and_optimal(void **state) {
  check_exact_and_optimal(*state, RC_OBJECTIVE_TIME_TO_SHORTFALL, 0);
}

static void test_success_then_time_exact_and_optimal(void **state) {
  check_exact_and_optimal(*state, RC_OBJECTIVE_SUCCESS_THEN_TIME, 0);
}

static void test_success_then_steps_exact_and_optimal(void **state) {
  check_exact_and_optimal(*state, RC_OBJECTIVE_SUCCESS_THEN_STEPS, 0);
}

/* The library's default objective is success-then-steps (docs/planner.md,
 * "Objectives"), and the library's default search (subsampled rollouts,
 * greedy seed, local search) reaches the oracle's optimum of it. */
static void test_default_objective_is_success_then_steps_and_optimal(void **state) {
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  assert_int_equal(cfg.objective, RC_OBJECTIVE_SUCCESS_THEN_STEPS);
  check_exact_and_optimal(*state, cfg.objective, 1);
}

static void test_unequal_weights_exact_and_optimal(void **state) {
  fixture_t *f = *state;
  unequal_weights(f);
  check_exact_and_optimal(f, RC_OBJECTIVE_SUCCESS_THEN_TIME, 0);
  fixture_prepare(f);
  unequal_weights(f);
  check_exact_and_optimal(f, RC_OBJECTIVE_TIME_TO_SHORTFALL, 0);
}

/* The defaults (subsampled rollouts, greedy seed, local search) on four
 * steps and unequal weights: the answer's loss is still its replay's. */
static void test_default_planner_losses_equal_replays(void **state) {
  fixture_t *f = *state;
  const size_t start = 12, horizon = f->mission.steps - start;
  advance_standard(f, start);
  unequal_weights(f);
  oracle_t *o = calloc(1, sizeof *o);
  assert_non_null(o);
  oracle_run(o, f, start);
  const double eps = lightest_share(&f->root);
  for (int k = 0; k < RC_OBJECTIVES; k++) {
    static rc_plan_t plan;
    plan_with(f, (rc_objective_t)k, 1, 2000, start, &plan);
    const shares_t s = oracle_shares(o, &plan, horizon);
    assert_true(fabs(plan.predicted_loss - value_of((rc_objective_t)k, s, horizon, eps)) < 1e-12);
    assert_true(fabs(plan.predicted_summed_risk - s.risk) < 1e-12);
    assert_true(fabs(plan.predicted_steps_met - ((double)horizon - s.lost)) < 1e-12);
  }
  oracle_free(o);
}

/* What an objective ranks second, after success: the lost steps
 * (success-then-time), or the lost steps and the steps short together
 * (success-then-steps). */
static double second_tier(rc_objective_t objective, shares_t s) {
  return objective == RC_OBJECTIVE_SUCCESS_THEN_STEPS ? s.lost + s.risk : s.lost;
}

/* Over every sequence: the objective's minimum has the least failure
 * probability (equal weights), or one within epsilon of it (unequal), and
 * among those the least second tier. */
static void check_dominance(fixture_t *f, rc_objective_t objective) {
  const size_t start = 12, horizon = f->mission.steps - start;
  oracle_t *o = calloc(1, sizeof *o);
  assert_non_null(o);
  oracle_run(o, f, start);
  const double eps = rc_objective_epsilon(&f->root);
  const double min_first = oracle_min(o, RC_OBJECTIVE_MISSION_SUCCESS, horizon, eps);
  size_t best = 0;
  double least_second = INFINITY;
  for (size_t k = 0; k < o->count; k++) {
    const double v = value_of(objective, o->shares[k], horizon, eps);
    best = v < value_of(objective, o->shares[best], horizon, eps) ? k : best;
    if (o->shares[k].first <= min_first + 1e-12) {
      const double second = second_tier(objective, o->shares[k]);
      least_second = second < least_second ? second : least_second;
    }
  }
  assert_true(o->shares[best].first < min_first + eps);
  if (fabs(eps - 1.0 / PARTICLES) < 1e-15) {
    assert_true(o->shares[best].first <= min_first + 1e-12);
    assert_true(second_tier(objective, o->shares[best]) <= least_second + 1e-12);
  }
  oracle_free(o);
}

static void test_lexicographic_success_dominates(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 12);
  check_dominance(f, RC_OBJECTIVE_SUCCESS_THEN_TIME);
  check_dominance(f, RC_OBJECTIVE_SUCCESS_THEN_STEPS);
  unequal_weights(f);
  check_dominance(f, RC_OBJECTIVE_SUCCESS_THEN_TIME);
  check_dominance(f, RC_OBJECTIVE_SUCCESS_THEN_STEPS);
}

/* The mission with its last three speeds (steps 13 to 15) replaced. */
static void last_three_speeds(fixture_t *f, double s13, double s14, double s15) {
  double speed[RC_MAX_STEPS];
  memcpy(speed, f->scenario.speed_mps, sizeof speed);
  speed[13] = s13;
  speed[14] = s14;
  speed[15] = s15;
  assert_int_equal(rc_mission_build(&f->mission, &f->scenario.vessel, &f->scenario.system, speed,
                                    f->mission.steps),
                   RC_OK);
}

/* A lost mission: after 13 standard steps, speeds 6.1, 6.1 and 5.5 m/s on
 * the last three, so that every sequence loses every particle. The
 * summed-risk optimum (risk 1.375) meets 1.0 step before the first
 * shortfall on average, the time-to-shortfall plan 1.25 (the oracle's
 * values, docs/planner.md). */
static void test_lost_mission_lasts_longer(void **state) {
  fixture_t *f = *state;
  const size_t start = 13;
  advance_standard(f, start);
  last_three_speeds(f, 6.1, 6.1, 5.5);
  static rc_plan_t risk_plan, time_plan, lex_plan;
  plan_with(f, RC_OBJECTIVE_SUMMED_RISK, 0, 3000, start, &risk_plan);
  plan_with(f, RC_OBJECTIVE_TIME_TO_SHORTFALL, 0, 3000, start, &time_plan);
  plan_with(f, RC_OBJECTIVE_SUCCESS_THEN_TIME, 0, 3000, start, &lex_plan);
  /* lost whatever the plan */
  assert_true(risk_plan.predicted_success < 1e-12 && time_plan.predicted_success < 1e-12);
  assert_true(time_plan.predicted_steps_met > risk_plan.predicted_steps_met + 0.2);
  assert_true(fabs(lex_plan.predicted_steps_met - time_plan.predicted_steps_met) < 1e-12);
  /* and summed risk is the worse for it */
  assert_true(time_plan.predicted_summed_risk > risk_plan.predicted_summed_risk);
}

/* A loss certain from the first step on (13 m/s at step 13: no plan meets
 * it for any particle, so every plan has the same success and the same
 * time to the first shortfall): success-then-time is indifferent to every
 * plan, success-then-steps still ranks them, and its plan is the summed-risk
 * optimum over every sequence (the oracle's), where the worst sequence
 * loses more. */
static void test_a_certain_loss_still_ranks_the_steps_after_it(void **state) {
  fixture_t *f = *state;
  const size_t start = 13, horizon = f->mission.steps - start;
  advance_standard(f, start);
  last_three_speeds(f, 13.0, 5.9, 6.0);
  oracle_t *o = calloc(1, sizeof *o);
  assert_non_null(o);
  oracle_run(o, f, start);
  const double eps = rc_objective_epsilon(&f->root);
  double least_risk = INFINITY, most_risk = 0.0, lex_low = INFINITY, lex_high = -INFINITY;
  for (size_t k = 0; k < o->count; k++) {
    const shares_t s = o->shares[k];
    assert_true(fabs(s.first - 1.0) < 1e-12 && fabs(s.lost - (double)horizon) < 1e-12);
    least_risk = s.risk < least_risk ? s.risk : least_risk;
    most_risk = s.risk > most_risk ? s.risk : most_risk;
    const double lex = value_of(RC_OBJECTIVE_SUCCESS_THEN_TIME, s, horizon, eps);
    lex_low = lex < lex_low ? lex : lex_low;
    lex_high = lex > lex_high ? lex : lex_high;
  }
  assert_true(lex_high - lex_low < 1e-12); /* success-then-time: every plan alike */
  assert_true(most_risk > least_risk + 0.5); /* but the plans differ */
  static rc_plan_t plan;
  plan_with(f, RC_OBJECTIVE_SUCCESS_THEN_STEPS, 1, 3000, start, &plan);
  assert_true(fabs(plan.predicted_summed_risk - least_risk) < 1e-12);
  oracle_free(o);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_names_round_trip),
      cmocka_unit_test_setup_teardown(test_weights_and_epsilon, setup, teardown),
      cmocka_unit_test_setup_teardown(test_epsilon_and_weights_at_the_edges, setup, teardown),
      cmocka_unit_test_setup_teardown(test_summed_risk_exact_and_optimal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_mission_success_exact_and_optimal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_time_to_shortfall_exact_and_optimal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_success_then_time_exact_and_optimal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_success_then_steps_exact_and_optimal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_default_objective_is_success_then_steps_and_optimal,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(test_unequal_weights_exact_and_optimal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_default_planner_losses_equal_replays, setup, teardown),
      cmocka_unit_test_setup_teardown(test_lexicographic_success_dominates, setup, teardown),
      cmocka_unit_test_setup_teardown(test_lost_mission_lasts_longer, setup, teardown),
      cmocka_unit_test_setup_teardown(test_a_certain_loss_still_ranks_the_steps_after_it, setup,
                                      teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
