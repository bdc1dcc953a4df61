/* The exact solution of small remaining problems (exact.h, docs/planner.md
 * "Small problems solved exactly"): the planner's answer equals the best of
 * every allowed sequence replayed from scratch, for each objective, with a
 * change penalty, with constraints and, per first configuration, for the
 * root's alternatives; it runs only where its bounds allow, and a deadline
 * cuts it short with an answer. */
#include "unit.h"

#include <math.h>

#include "exact.h"
#include "planner_fixture.h"

#define STANDARD(f) rc_system_standard(&(f)->scenario.system)

/* Every allowed sequence of the steps from `start`, replayed from scratch:
 * the least loss (summed risk or failure probability, plus penalties), and
 * per first configuration in first_best (when not NULL). With `cons`, only
 * the sequences it admits after `history`. */
typedef struct {
  fixture_t *f;
  size_t start;
  int mission_success;
  double penalty;
  const rc_constraints_t *cons;
  rc_history_t history;
  uint16_t allowed[RC_MAX_STEPS][RC_MAX_CONFIGURATIONS];
  size_t count[RC_MAX_STEPS];
  uint16_t seq[RC_MAX_STEPS];
  double best;
  double first_best[RC_MAX_CONFIGURATIONS];
  uint64_t sequences;
} brute_t;

static void brute_walk(brute_t *b, size_t d) {
  const size_t horizon = b->f->mission.steps - b->start;
  if (d == horizon) {
    if (b->cons != NULL) {
      const uint16_t *lists[RC_MAX_STEPS];
      for (size_t k = 0; k < horizon; k++) {
        lists[k] = b->allowed[k];
      }
      if (!rc_constraints_sequence_ok(b->cons, &b->history, b->seq, horizon, lists, b->count)) {
        return;
      }
    }
    int plan[RC_MAX_STEPS];
    for (size_t k = 0; k < horizon; k++) {
      plan[k] = b->seq[k];
    }
    const double loss =
        replay_loss(b->f, plan, b->start, STANDARD(b->f), b->mission_success, b->penalty);
    b->sequences++;
    b->best = fmin(b->best, loss);
    b->first_best[b->seq[0]] = fmin(b->first_best[b->seq[0]], loss);
    return;
  }
  for (size_t k = 0; k < b->count[d]; k++) {
    b->seq[d] = b->allowed[d][k];
    brute_walk(b, d + 1);
  }
}

static void brute_force(brute_t *b, fixture_t *f, size_t start) {
  const rc_system_t *sys = &f->scenario.system;
  b->f = f;
  b->start = start;
  b->best = INFINITY;
  for (size_t c = 0; c < RC_MAX_CONFIGURATIONS; c++) {
    b->first_best[c] = INFINITY;
  }
  for (size_t t = start; t < f->mission.steps; t++) {
    b->count[t - start] = 0;
    for (size_t c = 0; c < sys->configurations; c++) {
      if (rc_system_allowed(sys, c, t)) {
        b->allowed[t - start][b->count[t - start]++] = (uint16_t)c;
      }
    }
  }
  rc_history_start(&b->history, STANDARD(f));
  brute_walk(b, 0);
}

/* The defaults, every particle in the rollouts (their workspace is the
 * tree's; the exact solution runs none). */
static void exact_config(rc_planner_config_t *cfg) {
  rc_planner_config_default(cfg, PARTICLES);
  cfg->rollout_particles = PARTICLES;
}

/* A planner of cfg over `model` in the fixture's arena (into *planner when
 * not NULL), planning the fixture's root at `start` with seed 4. */
static rc_status_t plan_model(fixture_t *f, const rc_model_t *model,
                              const rc_planner_config_t *cfg, size_t start, rc_plan_t *plan,
                              rc_planner_t **planner) {
  rc_planner_config_t c = *cfg;
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&c, model, model, f->arena, f->arena_size, &st);
  assert_non_null(p);
  if (planner != NULL) {
    *planner = p;
  }
  rc_rng_t rng;
  rc_rng_seed(&rng, 4);
  return rc_planner_plan(p, &f->root, &f->mission, start, STANDARD(f), &rng, plan);
}

static rc_status_t plan_from(fixture_t *f, const rc_planner_config_t *cfg, size_t start,
                             rc_plan_t *plan) {
  return plan_model(f, &f->model, cfg, start, plan, NULL);
}

/* The sequences the steps from `start` allow, and their whole tree's nodes. */
static void tree_size(const fixture_t *f, size_t start, uint64_t *sequences, uint64_t *nodes) {
  *sequences = 1;
  *nodes = 0;
  for (size_t t = start; t < f->mission.steps; t++) {
    uint64_t allowed = 0;
    for (size_t c = 0; c < f->scenario.system.configurations; c++) {
      allowed += (uint64_t)rc_system_allowed(&f->scenario.system, c, t);
    }
    *sequences *= allowed;
    *nodes += *sequences;
  }
}

/* The answer is the brute force's optimum, found without the tree, with
 * fewer prefixes than the whole tree where the bound cuts. */
static const rc_plan_t *check_optimum(fixture_t *f, size_t start, rc_objective_t objective,
                                      double penalty) {
  rc_planner_config_t cfg;
  exact_config(&cfg);
  cfg.objective = objective;
  cfg.change_penalty = penalty;
  static rc_plan_t plan;
  assert_int_equal(plan_from(f, &cfg, start, &plan), RC_OK);
  static brute_t b;
  memset(&b, 0, sizeof b);
  b.mission_success = objective == RC_OBJECTIVE_MISSION_SUCCESS;
  b.penalty = penalty;
  brute_force(&b, f, start);
  uint64_t sequences, nodes;
  tree_size(f, start, &sequences, &nodes);
  assert_int_equal(b.sequences, sequences);
  print_message("start %zu: optimum %g of %llu sequences; %llu prefixes, %llu pruned\n", start,
                b.best, (unsigned long long)sequences, (unsigned long long)plan.stats.exact_nodes,
                (unsigned long long)plan.stats.exact_pruned);
  assert_true(plan.stats.exact);
  assert_true(plan.stats.exact_complete);
  assert_int_equal(plan.stats.iterations, 0);
  assert_int_equal(plan.stats.nodes, 1); /* the root alone: no tree was grown */
  assert_int_equal(plan.stats.improve_trials, 0);
  assert_true(plan.stats.exact_nodes <= nodes);
  assert_true(plan.stats.exact_leaves <= sequences);
  const int *seq = plan.plan;
  const double replayed = replay_loss(f, seq, start, STANDARD(f), b.mission_success, penalty);
  assert_true(fabs(replayed - b.best) < 1e-12);
  assert_true(fabs(plan.search_return + replayed) < 1e-12);
  return &plan;
}

static void the_last_steps_are_the_brute_force_optimum(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 13);
  for (size_t start = 13; start < 16; start++) {
    check_optimum(f, start, RC_OBJECTIVE_SUMMED_RISK, 0.0);
    check_optimum(f, start, RC_OBJECTIVE_MISSION_SUCCESS, 0.0);
    if (start < 15) {
      assert_true(rc_powerchain_transition(f->prop, &f->root, &f->root, (size_t)STANDARD(f),
                                           &f->mission.demand[start]) == RC_OK);
    }
  }
}

/* The bound must not cut a prefix whose completion is better: on three
 * steps it cuts some, and the answer is still the optimum. */
static void the_bound_cuts_but_keeps_the_optimum(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 13);
  assert_true(check_optimum(f, 13, RC_OBJECTIVE_SUMMED_RISK, 0.0)->stats.exact_pruned > 0);
}

static void a_change_penalty_is_part_of_the_optimum(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 13);
  check_optimum(f, 13, RC_OBJECTIVE_SUMMED_RISK, 0.02);
  check_optimum(f, 13, RC_OBJECTIVE_MISSION_SUCCESS, 0.5); /* larger than any risk: stay */
}

/* With explain, every first configuration's continuation is its own
 * optimum, known exactly. */
static void each_alternative_is_its_first_configurations_optimum(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 14);
  rc_planner_config_t cfg;
  exact_config(&cfg);
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK;
  cfg.explain = 1;
  rc_planner_t *p;
  static rc_plan_t plan;
  assert_int_equal(plan_model(f, &f->model, &cfg, 14, &plan, &p), RC_OK);
  assert_true(plan.stats.exact);
  static brute_t b;
  memset(&b, 0, sizeof b);
  brute_force(&b, f, 14);
  rc_alternative_t alt[RC_MAX_CONFIGURATIONS];
  const size_t n = rc_planner_root_alternatives(p, alt, RC_MAX_CONFIGURATIONS);
  assert_int_equal(n, b.count[0]);
  int distinct = 0;
  for (size_t k = 0; k < n; k++) {
    const double want = b.first_best[alt[k].configuration];
    assert_true(alt[k].continuation_exact);
    assert_int_equal(alt[k].visits, 0);
    assert_true(fabs(alt[k].continuation_loss - want) < 1e-12);
    distinct += fabs(want - b.best) > 1e-9;
  }
  assert_true(distinct > 0); /* the alternatives differ, so the check has teeth */
}

/* The fixture on scenarios/reference_constrained.ini, advanced to `step`
 * under the standard configuration. */
static void load_constrained(fixture_t *f, size_t step) {
  char path[1024];
  snprintf(path, sizeof path, "%s/scenarios/reference_constrained.ini", RECONF_SOURCE_DIR);
  static char text[1 << 16];
  unit_read_text(path, text, sizeof text);
  rc_scenario_default(&f->scenario);
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_parse(&f->scenario, text, &err), RC_OK);
  fixture_prepare(f);
  advance_standard(f, step);
}

/* With constraints the answer is the best sequence they admit. */
static void constraints_bound_the_optimum(void **state) {
  fixture_t *f = *state;
  load_constrained(f, 13);
  rc_planner_config_t cfg;
  exact_config(&cfg);
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK;
  static rc_plan_t plan;
  assert_int_equal(plan_from(f, &cfg, 13, &plan), RC_OK);
  assert_true(plan.stats.exact && plan.stats.exact_complete);
  static rc_constraints_t cons;
  rc_constraints_from_system(&cons, &f->scenario.system);
  static brute_t all, admitted;
  memset(&all, 0, sizeof all);
  memset(&admitted, 0, sizeof admitted);
  brute_force(&all, f, 13);
  admitted.cons = &cons;
  brute_force(&admitted, f, 13);
  print_message("constrained: %llu of %llu sequences admitted, optimum %g (unconstrained %g)\n",
                (unsigned long long)admitted.sequences, (unsigned long long)all.sequences,
                admitted.best, all.best);
  assert_true(admitted.sequences < all.sequences);
  const double replayed = replay_loss(f, plan.plan, 13, STANDARD(f), 0, 0.0);
  assert_true(fabs(replayed - admitted.best) < 1e-12);
  uint16_t seq[RC_MAX_STEPS];
  const uint16_t *lists[RC_MAX_STEPS];
  for (size_t k = 0; k < plan.steps; k++) {
    seq[k] = (uint16_t)plan.plan[k];
    lists[k] = admitted.allowed[k];
  }
  assert_true(rc_constraints_sequence_ok(&cons, &admitted.history, seq, plan.steps, lists,
                                         admitted.count));
}

/* With constraints the sequences the rules admit count, not the product of
 * the steps' configurations: the solver takes a remainder whose admitted
 * sequences fit the bound though the product does not, and leaves it to the
 * search when one fewer is allowed. */
static void the_rules_admitted_sequences_count(void **state) {
  fixture_t *f = *state;
  load_constrained(f, 13);
  static rc_constraints_t cons;
  rc_constraints_from_system(&cons, &f->scenario.system);
  static brute_t admitted;
  memset(&admitted, 0, sizeof admitted);
  admitted.cons = &cons;
  brute_force(&admitted, f, 13);
  uint64_t sequences, nodes;
  tree_size(f, 13, &sequences, &nodes);
  assert_true(admitted.sequences < sequences);
  rc_planner_config_t cfg;
  exact_config(&cfg);
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK;
  cfg.exact_sequences = admitted.sequences;
  static rc_plan_t plan;
  assert_int_equal(plan_from(f, &cfg, 13, &plan), RC_OK);
  assert_true(plan.stats.exact && plan.stats.exact_complete);
  assert_true(fabs(replay_loss(f, plan.plan, 13, STANDARD(f), 0, 0.0) - admitted.best) < 1e-12);
  cfg.exact_sequences = admitted.sequences - 1;
  assert_int_equal(plan_from(f, &cfg, 13, &plan), RC_OK);
  assert_false(plan.stats.exact);
  /* the admitted tree's prefixes count against an iteration budget too */
  cfg.exact_sequences = admitted.sequences;
  cfg.iterations = admitted.sequences;
  assert_int_equal(plan_from(f, &cfg, 13, &plan), RC_OK);
  assert_false(plan.stats.exact);
}

/* Off, over its sequence bound or over the iteration budget's nodes, the
 * tree search answers. */
static void the_search_answers_outside_the_bounds(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 13);
  uint64_t sequences, nodes;
  tree_size(f, 13, &sequences, &nodes);
  static rc_plan_t plan;
  rc_planner_config_t cfg;
  for (int k = 0; k < 3; k++) {
    exact_config(&cfg);
    if (k == 0) {
      cfg.exact_sequences = 0;
    } else if (k == 1) {
      cfg.exact_sequences = sequences - 1;
    } else {
      cfg.iterations = nodes - 1;
    }
    assert_int_equal(plan_from(f, &cfg, 13, &plan), RC_OK);
    assert_false(plan.stats.exact);
    assert_true(plan.stats.iterations > 0);
  }
  exact_config(&cfg);
  cfg.exact_sequences = sequences;
  cfg.iterations = nodes;
  assert_int_equal(plan_from(f, &cfg, 13, &plan), RC_OK);
  assert_true(plan.stats.exact);
  /* a deadline alone: the sequence bound decides */
  cfg.iterations = 0;
  cfg.deadline_ms = 60000.0;
  assert_int_equal(plan_from(f, &cfg, 13, &plan), RC_OK);
  assert_true(plan.stats.exact);
  /* the whole mission is far beyond it */
  cfg.exact_sequences = RC_MAX_EXACT_SEQUENCES;
  cfg.iterations = 50;
  cfg.deadline_ms = 0.0;
  fixture_prepare(f); /* the prior again: the whole mission */
  assert_int_equal(plan_from(f, &cfg, 0, &plan), RC_OK);
  assert_false(plan.stats.exact);
}

/* The bounds as the planner computes them: saturated products, the depth
 * the solver holds. */
static void the_bounds_saturate(void **state) {
  (void)state;
  static uint16_t list[RC_MAX_CONFIGURATIONS];
  const uint16_t *allowed[RC_MAX_STEPS];
  size_t count[RC_MAX_STEPS];
  for (size_t d = 0; d < RC_MAX_STEPS; d++) {
    allowed[d] = list;
    count[d] = RC_MAX_CONFIGURATIONS;
  }
  rc_improve_problem_t prob = {.allowed = allowed, .allowed_count = count, .horizon = 64};
  assert_true(rc_exact_sequences(&prob) == UINT64_MAX);
  assert_false(rc_exact_applies(NULL, &prob, UINT64_MAX, 0));
  prob.horizon = RC_EXACT_MAX_DEPTH; /* 1024^12 sequences: the products saturate */
  assert_true(rc_exact_sequences(&prob) == UINT64_MAX);
  assert_true(rc_exact_applies(NULL, &prob, UINT64_MAX, 0));
  assert_false(rc_exact_applies(NULL, &prob, UINT64_MAX, UINT64_MAX - 1));
  prob.horizon = 2;
  assert_true(rc_exact_sequences(&prob) == (uint64_t)RC_MAX_CONFIGURATIONS * RC_MAX_CONFIGURATIONS);
  assert_true(rc_exact_applies(NULL, &prob, UINT64_MAX, 0));
  assert_false(rc_exact_applies(NULL, &prob, UINT64_MAX, RC_MAX_CONFIGURATIONS));
  for (size_t d = 0; d < RC_MAX_STEPS; d++) {
    count[d] = 1;
  }
  prob.horizon = RC_EXACT_MAX_DEPTH;
  assert_true(rc_exact_applies(NULL, &prob, 1, 0));
  prob.horizon = RC_EXACT_MAX_DEPTH + 1; /* one sequence, but deeper than the solver holds */
  assert_false(rc_exact_applies(NULL, &prob, 1, 0));
  prob.horizon = 0;
  assert_false(rc_exact_applies(NULL, &prob, 1, 0));
}

/* A deadline on an injected clock (1 ms a read) that passes during the
 * walk: the answer is the best sequence found, at least the first plan,
 * and the stats say the walk was cut short. */
static void a_deadline_cuts_the_walk_short(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 13);
  unit_tick_clock_t ticks;
  const rc_clock_t clock = unit_tick_clock(&ticks, 1e-3);
  rc_planner_config_t cfg;
  exact_config(&cfg);
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK;
  cfg.iterations = 0;
  cfg.deadline_ms = 30.0;
  cfg.clock = &clock;
  static rc_plan_t plan;
  assert_int_equal(plan_from(f, &cfg, 13, &plan), RC_OK);
  assert_true(plan.stats.exact);
  assert_false(plan.stats.exact_complete);
  assert_true(plan.stats.deadline_hit);
  assert_true(plan.stats.exact_nodes > 0 && plan.stats.exact_nodes < 30);
  const double replayed = replay_loss(f, plan.plan, 13, STANDARD(f), 0, 0.0);
  assert_true(fabs(plan.search_return + replayed) < 1e-12);
  /* One read of 1 ms past a deadline of 1 ms: no sequence is whole. */
  unit_tick_clock_t late;
  const rc_clock_t late_clock = unit_tick_clock(&late, 1e-3);
  cfg.clock = &late_clock;
  cfg.deadline_ms = 1.0;
  cfg.greedy_seed = 0;
  assert_int_equal(plan_from(f, &cfg, 13, &plan), RC_E_DEADLINE);
}

/* Three gensets and two motors (21 configurations, 441 sequences on the
 * last two steps): the optimum again. */
static void three_gensets_last_steps(void **state) {
  fixture_t *f = *state;
  use_three_gensets(f);
  advance_standard(f, 14);
  check_optimum(f, 14, RC_OBJECTIVE_SUMMED_RISK, 0.0);
  check_optimum(f, 14, RC_OBJECTIVE_MISSION_SUCCESS, 0.0);
}

/* A cancel that comes during the walk (the injected clock sets it at a
 * fixed read): the best sequence so far, the walk marked incomplete. */
static void a_cancel_stops_the_walk(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 13);
  atomic_int flag;
  atomic_init(&flag, 0);
  unit_tick_clock_t ticks;
  const rc_clock_t clock = unit_tick_clock(&ticks, 1e-3);
  ticks.cancel = &flag;
  ticks.cancel_at = 20;
  rc_planner_config_t cfg;
  exact_config(&cfg);
  cfg.deadline_ms = 1e6;
  cfg.clock = &clock;
  cfg.cancel = &flag;
  static rc_plan_t plan;
  assert_int_equal(plan_from(f, &cfg, 13, &plan), RC_OK);
  assert_true(plan.stats.exact && plan.stats.cancelled);
  assert_false(plan.stats.exact_complete);
  assert_false(plan.stats.deadline_hit);
  assert_true(plan.chosen >= 0);
}

/* A model whose step fails at its k-th call (the fixture's otherwise). */
typedef struct {
  rc_model_t inner;
  unsigned calls, fail_at;
} failing_t;

static failing_t failing;

static rc_status_t failing_step(void *self, rc_particles_t *set, size_t group, size_t config,
                                const rc_mission_t *mission, size_t step) {
  (void)self;
  if (++failing.calls == failing.fail_at) {
    return RC_E_SOLVER;
  }
  return failing.inner.ops->step_group(failing.inner.self, set, group, config, mission, step);
}

/* A failing step anywhere in the walk is the plan's error. */
static void a_failing_step_is_reported(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 14);
  static rc_model_ops_t ops;
  ops = *f->model.ops;
  ops.step_group = failing_step;
  failing.inner = f->model;
  rc_model_t model = f->model;
  model.ops = &ops;
  rc_planner_config_t cfg;
  exact_config(&cfg);
  cfg.greedy_seed = 0; /* the walk makes every step */
  for (unsigned k = 1; k <= 40; k += 13) {
    failing.calls = 0;
    failing.fail_at = k;
    static rc_plan_t plan;
    assert_int_equal(plan_model(f, &model, &cfg, 14, &plan, NULL), RC_E_SOLVER);
  }
}

/* The solver's own refusals: a horizon it does not hold, an arena too
 * small for it. */
static void the_solver_refuses_what_it_cannot_hold(void **state) {
  fixture_t *f = *state;
  rc_arena_t arena;
  rc_arena_init(&arena, f->arena, 64);
  assert_null(rc_exact_create(&f->model, &arena));
  rc_arena_init(&arena, f->arena, f->arena_size);
  rc_exact_t *ex = rc_exact_create(&f->model, &arena);
  assert_non_null(ex);
  const uint16_t *allowed[RC_MAX_STEPS] = {0};
  size_t count[RC_MAX_STEPS] = {0};
  rc_improve_problem_t prob = {.root = &f->root, .mission = &f->mission, .allowed = allowed,
                               .allowed_count = count, .previous = -1};
  uint16_t actions[RC_MAX_STEPS];
  double ret = -INFINITY;
  rc_exact_stats_t stats;
  prob.horizon = 0;
  assert_int_equal(rc_exact_solve(ex, &prob, NULL, actions, &ret, &stats), RC_E_INVALID_ARG);
  prob.horizon = RC_EXACT_MAX_DEPTH + 1;
  assert_int_equal(rc_exact_solve(ex, &prob, NULL, actions, &ret, &stats), RC_E_INVALID_ARG);
  assert_true(ret == -INFINITY);
}

static void bad_bound_is_refused(void **state) {
  (void)state;
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.exact_sequences = RC_MAX_EXACT_SEQUENCES + 1;
  const char *why = NULL;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
  assert_non_null(why);
  assert_non_null(strstr(why, "exact sequences"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(the_last_steps_are_the_brute_force_optimum, setup, teardown),
      cmocka_unit_test_setup_teardown(the_bound_cuts_but_keeps_the_optimum, setup, teardown),
      cmocka_unit_test_setup_teardown(a_change_penalty_is_part_of_the_optimum, setup, teardown),
      cmocka_unit_test_setup_teardown(each_alternative_is_its_first_configurations_optimum, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(constraints_bound_the_optimum, setup, teardown),
      cmocka_unit_test_setup_teardown(the_rules_admitted_sequences_count, setup, teardown),
      cmocka_unit_test_setup_teardown(the_search_answers_outside_the_bounds, setup, teardown),
      cmocka_unit_test(the_bounds_saturate),
      cmocka_unit_test_setup_teardown(a_deadline_cuts_the_walk_short, setup, teardown),
      cmocka_unit_test_setup_teardown(three_gensets_last_steps, setup, teardown),
      cmocka_unit_test_setup_teardown(a_cancel_stops_the_walk, setup, teardown),
      cmocka_unit_test_setup_teardown(a_failing_step_is_reported, setup, teardown),
      cmocka_unit_test_setup_teardown(the_solver_refuses_what_it_cannot_hold, setup, teardown),
      cmocka_unit_test(bad_bound_is_refused),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
