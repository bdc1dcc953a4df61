/* MCTSUP planner: exhaustive search is the oracle on short missions; the
 * search is reproducible, lives in its arena, keeps its deadline and rejects
 * bad settings. */
#define _POSIX_C_SOURCE 200809L /* nanosleep */
#include "unit.h"

#include <pthread.h>
#include <stdatomic.h>
#include <time.h>

#include "planner_fixture.h"

#define STANDARD(f) rc_system_standard(&(f)->scenario.system)

/* Exhaustive search over every configuration sequence from `step` to the
 * end: the best summed risk (or failure probability) by depth-first search. */
typedef struct {
  fixture_t *f;
  rc_particles_t level[RC_MAX_STEPS + 1];
  unsigned char short_flags[RC_MAX_STEPS + 1][PARTICLES];
  int mission_success;
} oracle_t;

static double oracle_best(oracle_t *o, size_t depth, size_t t) {
  fixture_t *f = o->f;
  if (t >= f->mission.steps) {
    return 0.0;
  }
  double best = 1e300;
  const rc_system_t *sys = &f->scenario.system;
  for (size_t a = 0; a < sys->configurations; a++) {
    if (!rc_system_allowed(sys, a, t)) {
      continue;
    }
    rc_particles_t *next = &o->level[depth + 1];
    assert_int_equal(
        rc_powerchain_transition(f->prop, &o->level[depth], next, a, &f->mission.demand[t]),
        RC_OK);
    double loss = 0.0;
    for (size_t i = 0; i < PARTICLES; i++) {
      int is_short = rc_powerchain_is_short(sys, next, i, a, &f->mission.demand[t]);
      int was_short = o->short_flags[depth][i];
      o->short_flags[depth + 1][i] = (unsigned char)(was_short || is_short);
      loss += (o->mission_success ? (is_short && !was_short) : is_short) * next->weight[i];
    }
    double total = loss + oracle_best(o, depth + 1, t + 1);
    best = total < best ? total : best;
  }
  return best;
}

static double exhaustive_optimum(fixture_t *f, size_t step, int mission_success) {
  oracle_t *o = calloc(1, sizeof *o);
  assert_non_null(o);
  o->f = f;
  o->mission_success = mission_success;
  void *mem[RC_MAX_STEPS + 1] = {0};
  size_t levels = f->mission.steps - step + 1;
  for (size_t d = 0; d < levels; d++) {
    const size_t bytes = rc_particles_bytes(&f->scenario.system, PARTICLES);
    mem[d] = malloc(bytes);
    assert_int_equal(rc_particles_init(&o->level[d], &f->scenario.system, PARTICLES, mem[d], bytes),
                     RC_OK);
  }
  assert_int_equal(rc_particles_copy(&o->level[0], &f->root), RC_OK);
  double best = oracle_best(o, 0, step);
  for (size_t d = 0; d < levels; d++) {
    free(mem[d]);
  }
  free(o);
  return best;
}

static rc_planner_t *make_planner(fixture_t *f, rc_planner_config_t *cfg, size_t arena_size) {
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(cfg, &f->model, &f->model, f->arena, arena_size, &st);
  assert_int_equal(st, RC_OK);
  assert_non_null(p);
  return p;
}

static void full_particle_config(rc_planner_config_t *cfg, uint64_t iterations) {
  rc_planner_config_default(cfg, PARTICLES);
  cfg->rollout_particles = PARTICLES; /* rollouts on the tree's workspace */
  cfg->iterations = iterations;
}

static void check_planner_matches_oracle(void **state, size_t start, uint64_t iterations,
                                         rc_objective_t objective, rc_answer_t answer) {
  fixture_t *f = *state;
  advance_standard(f, start);
  int success = objective == RC_OBJECTIVE_MISSION_SUCCESS;
  double optimum = exhaustive_optimum(f, start, success);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, iterations);
  cfg.objective = objective;
  cfg.answer = answer;
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  assert_int_equal(
      rc_planner_plan(p, &f->root, &f->mission, start, STANDARD(f), &rng, &plan),
      RC_OK);
  assert_int_equal(plan.steps, f->mission.steps - start);
  double achieved = success ? 1.0 - plan.predicted_success : plan.predicted_summed_risk;
  /* Rollouts ran on the tree's workspace with every particle, so the search's
   * own value of the best sequence is exactly the replayed plan's. */
  if (answer == RC_ANSWER_BEST_SEQUENCE) {
    assert_true(fabs(plan.search_return + achieved) < 1e-12);
  }
  /* The oracle has real risk to minimise, and the planner finds its optimum. */
  assert_true(optimum > 0.0);
  assert_true(achieved <= optimum + 1e-9);
  assert_true(achieved >= optimum - 1e-9);
}

/* The defaults roll out on a subsample (RC_DEFAULT_ROLLOUT_PARTICLES of the
 * PARTICLES) and judge candidate sequences on all particles: the answer is
 * still the exhaustive optimum, and the search's value of it is exact. */
static void check_default_planner_matches_oracle(void **state, size_t start) {
  fixture_t *f = *state;
  advance_standard(f, start);
  const double optimum = exhaustive_optimum(f, start, 0);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 3000;
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK; /* the oracle's; the default's is test_objective's */
  assert_int_equal(cfg.rollout_particles, RC_DEFAULT_ROLLOUT_PARTICLES);
  assert_true(cfg.rollout_particles < PARTICLES);
  rc_powerchain_t *roll = rc_powerchain_create(&f->scenario.system, cfg.rollout_particles);
  assert_non_null(roll);
  const rc_model_t roll_model = rc_powerchain_model(roll);
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, &roll_model, f->arena, f->arena_size, &st);
  assert_non_null(p);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  assert_int_equal(
      rc_planner_plan(p, &f->root, &f->mission, start, STANDARD(f), &rng, &plan),
      RC_OK);
  assert_true(optimum > 0.0);
  assert_true(fabs(plan.predicted_summed_risk - optimum) < 1e-9);
  assert_true(fabs(plan.search_return + plan.predicted_summed_risk) < 1e-12);
  /* Some sequences were replayed on all particles, not every one. */
  assert_true(plan.stats.exact_replays > 0);
  assert_true(plan.stats.exact_replays < plan.stats.iterations);
  rc_powerchain_destroy(roll);
}

static void test_default_subsampled_rollouts_three_steps_optimal(void **state) {
  check_default_planner_matches_oracle(state, 13);
}

static void test_default_subsampled_rollouts_four_steps_optimal(void **state) {
  check_default_planner_matches_oracle(state, 12);
}

static void test_three_step_plan_is_optimal(void **state) {
  check_planner_matches_oracle(state, 13, 3000, RC_OBJECTIVE_SUMMED_RISK,
                              RC_ANSWER_BEST_SEQUENCE);
}

static void test_most_visited_answer_is_optimal_on_three_steps(void **state) {
  check_planner_matches_oracle(state, 13, 3000, RC_OBJECTIVE_SUMMED_RISK,
                              RC_ANSWER_MOST_VISITED);
}

static void test_four_step_plan_is_optimal(void **state) {
  check_planner_matches_oracle(state, 12, 20000, RC_OBJECTIVE_SUMMED_RISK,
                              RC_ANSWER_BEST_SEQUENCE);
}

static void test_mission_success_plan_is_optimal(void **state) {
  check_planner_matches_oracle(state, 13, 3000, RC_OBJECTIVE_MISSION_SUCCESS,
                              RC_ANSWER_BEST_SEQUENCE);
}

static void test_better_than_standard_on_the_whole_mission(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.rollout_particles = PARTICLES;
  cfg.iterations = 2000;
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 2);
  assert_int_equal(
      rc_planner_plan(p, &f->root, &f->mission, 0, STANDARD(f), &rng, &plan),
      RC_OK);
  /* the standard plan's risk, computed directly */
  double standard = 0.0;
  for (size_t t = 0; t < f->mission.steps; t++) {
    advance_standard(f, 0);
    assert_int_equal(rc_powerchain_transition(f->prop, &f->root, &f->root, (size_t)STANDARD(f),
                                              &f->mission.demand[t]),
                     RC_OK);
    standard += rc_powerchain_risk(&f->scenario.system, &f->root, (size_t)STANDARD(f),
                                   &f->mission.demand[t]);
  }
  print_message("standard %g planned %g\n", standard, plan.predicted_summed_risk);
  assert_true(standard > 0.5);
  assert_true(plan.predicted_summed_risk < standard / 2);
  assert_int_equal(plan.steps, f->mission.steps);
  assert_true(plan.tree_depth >= 1);
  assert_true(plan.stats.nodes > 1 && plan.stats.nodes <= plan.stats.node_capacity);
}

static void plan_once(fixture_t *f, const rc_planner_config_t *cfg, size_t arena_size,
                      uint64_t seed, rc_plan_t *plan) {
  rc_planner_config_t c = *cfg;
  rc_planner_t *p = make_planner(f, &c, arena_size);
  rc_rng_t rng;
  rc_rng_seed(&rng, seed);
  assert_int_equal(
      rc_planner_plan(p, &f->root, &f->mission, 8, STANDARD(f), &rng, plan),
      RC_OK);
}

static void test_same_seed_same_plan(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 8);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 1500;
  rc_powerchain_t *roll = rc_powerchain_create(&f->scenario.system, cfg.rollout_particles);
  assert_non_null(roll);
  assert_int_equal(rc_powerchain_set_integrator(roll, RC_INTEGRATOR_RK4, 4), RC_OK);
  const rc_model_t roll_model = rc_powerchain_model(roll);
  static rc_plan_t a, b;
  for (int run = 0; run < 2; run++) {
    rc_status_t st;
    rc_planner_t *p = rc_planner_create(&cfg, &f->model, &roll_model, f->arena, f->arena_size, &st);
    assert_non_null(p);
    rc_rng_t rng;
    rc_rng_seed(&rng, 42);
    assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 8, STANDARD(f),
                                     &rng, run ? &b : &a),
                     RC_OK);
  }
  assert_same_plan(&a, &b);
  rc_powerchain_destroy(roll);
}

/* Nodes that recompute their states from an ancestor see exactly what a
 * stored set would give them: the search is the same either way. */
static void test_recomputed_states_equal_stored_states(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 8);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 800);
  static rc_plan_t stored, recomputed;
  plan_once(f, &cfg, f->arena_size, 9, &stored);
  assert_true(stored.stats.stored_sets > 100);
  cfg.max_stored_sets = 0;
  plan_once(f, &cfg, f->arena_size, 9, &recomputed);
  assert_int_equal(recomputed.stats.stored_sets, 0);
  assert_same_plan(&stored, &recomputed);
}

/* The safe-group shortcuts (skip_safe_groups) are exact: with them off the
 * search takes the same path and gives the same plan, only with more group
 * steps (on the reference, the engines are never stepped in rollouts). */
static void test_safe_group_shortcuts_change_no_plan(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 8);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 800);
  static rc_plan_t fast, slow;
  plan_once(f, &cfg, f->arena_size, 5, &fast);
  assert_int_equal(fast.stats.rollout_skipped_groups, 1u); /* the engine group */
  cfg.skip_safe_groups = 0;
  plan_once(f, &cfg, f->arena_size, 5, &slow);
  assert_int_equal(slow.stats.rollout_skipped_groups, 0u);
  assert_same_plan(&fast, &slow);
  assert_true(fast.search_return == slow.search_return);
  assert_true(fast.stats.group_steps < slow.stats.group_steps);
}

/* Plans the reference from step 8 with 6 restarts (the local search's work
 * alone), with a shortcut on and then switched off by `switch_off`: the
 * same draws must try and adopt the same sequences and give the same plan,
 * the shortcut only saving restart work. */
static void check_shortcut_only_saves_restart_work(fixture_t *f, const char *what,
                                                   void (*switch_off)(rc_planner_config_t *)) {
  advance_standard(f, 8);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 300);
  cfg.improve_kicks = 6;
  cfg.improve_kick_share = 0.0; /* a count of restarts, no work bound */
  static rc_plan_t with, without;
  plan_once(f, &cfg, f->arena_size, 5, &with);
  switch_off(&cfg);
  plan_once(f, &cfg, f->arena_size, 5, &without);
  assert_same_plan(&with, &without);
  assert_true(with.search_return == without.search_return);
  assert_int_equal(with.stats.improve_kicks, 6);
  assert_int_equal(with.stats.improve_trials, without.stats.improve_trials);
  assert_int_equal(with.stats.improvements, without.stats.improvements);
  print_message("restarts' work: %llu particle group steps with %s, %llu without\n",
                (unsigned long long)with.stats.kick_work, what,
                (unsigned long long)without.stats.kick_work);
  assert_true(with.stats.kick_work > 0);
  assert_true(with.stats.kick_work < without.stats.kick_work);
}

static void no_safe_group_shortcuts(rc_planner_config_t *cfg) { cfg->skip_safe_groups = 0; }
static void no_shared_group_states(rc_planner_config_t *cfg) { cfg->share_group_states = 0; }

/* The local search's trials use the same bound: past the last step where a
 * group it changed can fall short, a trial does not step it. */
static void test_safe_group_shortcuts_shorten_local_search_trials(void **state) {
  check_shortcut_only_saves_restart_work(*state, "safe steps", no_safe_group_shortcuts);
}

/* The local search keeps the states of the group histories it stepped
 * (with share_group_states): later passes and restarts copy them instead of
 * stepping again, which gives the same states. */
static void test_local_search_recalls_group_states_exactly(void **state) {
  check_shortcut_only_saves_restart_work(*state, "recall", no_shared_group_states);
}

static void test_tiny_arena_still_answers(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 8);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 500);
  size_t tiny = rc_planner_min_bytes(&cfg, &f->model);
  assert_true(tiny > 0);
  static rc_plan_t plan;
  plan_once(f, &cfg, tiny, 3, &plan);
  assert_true(plan.chosen >= 0);
  assert_int_equal(plan.stats.iterations, 500);
  assert_true(plan.stats.arena_full);
  assert_true(plan.stats.nodes <= plan.stats.node_capacity);
  assert_true(plan.stats.arena_bytes <= tiny);
  for (size_t k = 0; k < plan.steps; k++) {
    assert_true(plan.plan[k] >= 0);
    assert_true(plan.predicted_risk[k] >= 0.0 && plan.predicted_risk[k] <= 1.0);
  }
  /* one byte less is refused */
  rc_status_t st;
  assert_null(rc_planner_create(&cfg, &f->model, &f->model, f->arena, tiny - 1, &st));
  assert_int_equal(st, RC_E_NO_MEMORY);
}

/* The configuration allowed at `step` that is c with group g's subset set
 * to `subset`, or -1. */
static int with_subset(const rc_system_t *sys, int c, size_t g, unsigned subset, size_t step) {
  rc_configuration_t want = sys->configuration[c];
  want.subset[g] = (uint8_t)subset;
  const int k = rc_system_configuration_index(sys, &want);
  return k >= 0 && rc_system_allowed(sys, (size_t)k, step) ? k : -1;
}

/* No replacement of one group's subset by another at every step from some
 * step on where the group has it (the other groups as they are) beats the
 * plan; returns how many it replayed. */
static size_t check_no_substitution_helps(fixture_t *f, const rc_plan_t *plan, size_t start,
                                          int success, double penalty, double best) {
  const rc_system_t *sys = &f->scenario.system;
  int trial[RC_MAX_STEPS];
  size_t tried = 0;
  for (size_t g = 0; g < sys->groups; g++) {
    for (size_t d = 0; d < plan->steps; d++) {
      const unsigned old = sys->configuration[plan->plan[d]].subset[g];
      for (unsigned subset = 0; subset < 1u << sys->group[g].units; subset++) {
        memcpy(trial, plan->plan, plan->steps * sizeof *trial);
        size_t changed = 0;
        for (size_t u = d; u < plan->steps && subset != old; u++) {
          const int c = sys->configuration[plan->plan[u]].subset[g] == old
                            ? with_subset(sys, plan->plan[u], g, subset, start + u)
                            : -1;
          changed += c >= 0;
          trial[u] = c >= 0 ? c : trial[u];
        }
        if (changed >= 2) {
          tried++;
          assert_true(replay_loss(f, trial, start, STANDARD(f), success, penalty) >= best - 1e-12);
        }
      }
    }
  }
  return tried;
}

/* No exchange of one group's subsets between two steps (the other groups
 * as they are) beats the plan; returns how many it replayed. */
static size_t check_no_group_swap_helps(fixture_t *f, const rc_plan_t *plan, size_t start,
                                        int success, double penalty, double best) {
  const rc_system_t *sys = &f->scenario.system;
  int trial[RC_MAX_STEPS];
  size_t tried = 0;
  for (size_t g = 0; g < sys->groups; g++) {
    for (size_t d = 0; d < plan->steps; d++) {
      for (size_t u = d + 1; u < plan->steps; u++) {
        const unsigned at_d = sys->configuration[plan->plan[d]].subset[g];
        const unsigned at_u = sys->configuration[plan->plan[u]].subset[g];
        const int cd = with_subset(sys, plan->plan[d], g, at_u, start + d);
        const int cu = with_subset(sys, plan->plan[u], g, at_d, start + u);
        if (at_d == at_u || cd < 0 || cu < 0) {
          continue;
        }
        memcpy(trial, plan->plan, plan->steps * sizeof *trial);
        trial[d] = cd;
        trial[u] = cu;
        tried++;
        assert_true(replay_loss(f, trial, start, STANDARD(f), success, penalty) >= best - 1e-12);
      }
    }
  }
  return tried;
}

/* The local search on the best sequence (improve.c): with only the root's
 * children searched, it must end where no single change of one step helps
 * and no substitution or exchange of one group's subsets does (checked by full replays
 * of every such change), never worse than the
 * search alone, with a return that is exactly the plan's replayed loss;
 * for each objective, with and without a change penalty, on the reference
 * and on three gensets (where the groups' histories differ more). */
static void check_local_optimum(fixture_t *f, size_t start, int success, double penalty) {
  advance_standard(f, start);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 1; /* the root's children only: the rest is the local search's */
  cfg.objective = success ? RC_OBJECTIVE_MISSION_SUCCESS : RC_OBJECTIVE_SUMMED_RISK;
  cfg.change_penalty = penalty;
  rc_powerchain_t *roll = rc_powerchain_create(&f->scenario.system, cfg.rollout_particles);
  const rc_model_t roll_model = rc_powerchain_model(roll);
  static rc_plan_t plan, alone;
  rc_status_t st;
  for (int improve = 0; improve < 2; improve++) {
    cfg.improve = improve ? RC_IMPROVE_LOCAL : RC_IMPROVE_NONE;
    rc_planner_t *p = rc_planner_create(&cfg, &f->model, &roll_model, f->arena, f->arena_size, &st);
    assert_non_null(p);
    rc_rng_t rng;
    rc_rng_seed(&rng, 3);
    assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, start, STANDARD(f), &rng,
                                     improve ? &plan : &alone),
                     RC_OK);
  }
  const int previous = STANDARD(f);
  const double best = replay_loss(f, plan.plan, start, previous, success, penalty);
  assert_true(fabs(plan.search_return + best) < 1e-12);
  assert_true(best <= replay_loss(f, alone.plan, start, previous, success, penalty) + 1e-12);
  assert_true(plan.stats.improve_trials > 0);
  const rc_system_t *sys = &f->scenario.system;
  int trial[RC_MAX_STEPS];
  for (size_t d = 0; d < plan.steps; d++) {
    for (size_t a = 0; a < sys->configurations; a++) {
      if (!rc_system_allowed(sys, a, start + d) || (int)a == plan.plan[d]) {
        continue;
      }
      memcpy(trial, plan.plan, plan.steps * sizeof *trial);
      trial[d] = (int)a;
      assert_true(replay_loss(f, trial, start, previous, success, penalty) >= best - 1e-12);
    }
  }
  assert_true(check_no_substitution_helps(f, &plan, start, success, penalty, best) > 0);
  assert_true(check_no_group_swap_helps(f, &plan, start, success, penalty, best) > 0);
  rc_powerchain_destroy(roll);
}

static void test_local_search_ends_at_a_local_optimum(void **state) {
  fixture_t *f = *state;
  check_local_optimum(f, 6, 0, 0.0);
}

static void test_local_search_mission_success_with_penalty(void **state) {
  fixture_t *f = *state;
  check_local_optimum(f, 6, 1, 0.01);
}

static void test_local_search_three_gensets(void **state) {
  fixture_t *f = *state;
  use_three_gensets(f);
  check_local_optimum(f, 4, 0, 0.0);
}

/* Plan a problem of the suite (scenarios/suite, docs/suite.md) on the
 * fixture's particles from the greedy plan alone (one iteration, no
 * restarts); *best is the answer's replayed summed risk, which must equal
 * the planner's return. */
static void plan_suite_problem(fixture_t *f, const char *file, rc_plan_t *plan, double *best) {
  char path[1024];
  snprintf(path, sizeof path, "%s/scenarios/suite/%s", RECONF_SOURCE_DIR, file);
  static char text[1 << 16];
  unit_read_text(path, text, sizeof text);
  rc_scenario_default(&f->scenario);
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_parse(&f->scenario, text, &err), RC_OK);
  fixture_prepare(f);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 1);
  cfg.improve_kicks = 0;
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK;
  const size_t arena_size = 64u << 20; /* up to seven units' sets over 30 steps */
  void *arena = malloc(arena_size);
  assert_non_null(arena);
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, &f->model, arena, arena_size, &st);
  assert_int_equal(st, RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, 3);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 0, STANDARD(f), &rng, plan), RC_OK);
  free(arena);
  *best = replay_loss(f, plan->plan, 0, STANDARD(f), 0, 0.0);
  print_message("%s: summed risk %g after %llu trials\n", file, *best,
                (unsigned long long)plan->stats.improve_trials);
  assert_true(*best > 0.0);
  assert_true(fabs(plan->search_return + *best) < 1e-12);
}

/* Two suite problems on which the other moves end where giving one group's
 * work to other units wherever it comes still helps (p36: three gensets
 * and three motors, which genset pair runs first; p47: two engines and
 * three motors, which engine rests on alternate steps): the local search
 * must end where no substitution helps. */
static void test_local_search_substitutes_one_groups_subset(void **state) {
  fixture_t *f = *state;
  static rc_plan_t plan;
  double best;
  plan_suite_problem(f, "p36-gensets_motors-long_high-27.ini", &plan, &best);
  assert_true(check_no_substitution_helps(f, &plan, 0, 0, 0.0, best) > 0);
  plan_suite_problem(f, "p47-three_motors-alternating-15.ini", &plan, &best);
  assert_true(check_no_substitution_helps(f, &plan, 0, 0, 0.0, best) > 0);
}

/* A suite problem on which the other moves end where moving one group's
 * subset from one step to another still helps (p08: two engines and two
 * motors, whose rests the other moves cannot exchange where the engines
 * differ too): the local search must end where no such exchange helps. */
static void test_local_search_exchanges_one_groups_subsets(void **state) {
  fixture_t *f = *state;
  static rc_plan_t plan;
  double best;
  plan_suite_problem(f, "p08-small_engines-alternating-20.ini", &plan, &best);
  assert_true(check_no_group_swap_helps(f, &plan, 0, 0, 0.0, best) > 0);
}

/* Restarts of the local search from kicked incumbents (improve_kicks):
 * they only ever replace the answer by a better one, so with the same seed
 * (the same search before them) the plan is never worse than without, its
 * return is still exactly its replayed loss, and the kicks did run. */
static void test_kicks_never_worsen_the_local_optimum(void **state) {
  fixture_t *f = *state;
  use_three_gensets(f);
  advance_standard(f, 4);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 1;
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK; /* replay_loss's */
  rc_powerchain_t *roll = rc_powerchain_create(&f->scenario.system, cfg.rollout_particles);
  const rc_model_t roll_model = rc_powerchain_model(roll);
  static rc_plan_t kicked, plain;
  for (int kicks = 0; kicks < 2; kicks++) {
    cfg.improve_kicks = kicks ? 24 : 0;
    cfg.improve_kick_share = 0.0; /* a count of restarts, no work bound */
    rc_status_t st;
    rc_planner_t *p = rc_planner_create(&cfg, &f->model, &roll_model, f->arena, f->arena_size, &st);
    assert_non_null(p);
    rc_rng_t rng;
    rc_rng_seed(&rng, 5);
    assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 4, STANDARD(f), &rng,
                                     kicks ? &kicked : &plain),
                     RC_OK);
  }
  const double with = replay_loss(f, kicked.plan, 4, STANDARD(f), 0, 0.0);
  const double without = replay_loss(f, plain.plan, 4, STANDARD(f), 0, 0.0);
  print_message("summed risk without kicks %g, with %g\n", without, with);
  assert_true(fabs(kicked.search_return + with) < 1e-12);
  assert_true(with <= without + 1e-12);
  assert_true(kicked.stats.improve_trials > plain.stats.improve_trials);
  assert_true(kicked.stats.improve_kicks == 24 || with == 0.0);
  rc_powerchain_destroy(roll);
}

/* One planner, decisions at steps 0, 3, 6 and 9 of a mission with the
 * restarts cut short by their work bound: every run of the local search
 * rebuilds its sequence from the root, whatever the run or restart before
 * it left in the paths, checkpoints and the store of group states, so the
 * answer's return is exactly its replayed loss. (A rebuild that copied the
 * states a cut-off run had left before its last path's start planned with
 * another root's states: plans of several times the optimal risk.) */
static void test_restarts_keep_the_return_exact(void **state) {
  fixture_t *f = *state;
  for (int system = 0; system < 2; system++) {
    if (system == 1) {
      use_three_gensets(f);
    }
    for (int objective = 0; objective < 2; objective++) {
      rc_planner_config_t cfg;
      full_particle_config(&cfg, 300);
      cfg.objective = objective ? RC_OBJECTIVE_SUCCESS_THEN_TIME : RC_OBJECTIVE_SUMMED_RISK;
      cfg.improve_kicks = 100000;
      cfg.improve_kick_share = 0.5;
      rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
      rc_rng_t rng;
      rc_rng_seed(&rng, 3);
      const int fallback = STANDARD(f);
      uint64_t kicks = 0;
      for (size_t step = 0; step < 12; step += 3) {
        static rc_plan_t plan;
        assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, step, step ? fallback : -1,
                                         &rng, &plan),
                         RC_OK);
        kicks += plan.stats.improve_kicks;
        assert_true(fabs(plan.search_return + plan.predicted_loss) < 1e-12);
        if (!objective) {
          const double replayed = replay_loss(f, plan.plan, step, step ? fallback : -1, 0, 0.0);
          assert_true(fabs(plan.search_return + replayed) < 1e-12);
        }
        for (size_t t = step; t < step + 3; t++) { /* the plan's first three steps */
          assert_int_equal(rc_powerchain_transition(f->prop, &f->root, &f->root,
                                                    (size_t)plan.plan[t - step],
                                                    &f->mission.demand[t]),
                           RC_OK);
        }
      }
      assert_true(kicks > 0);
      fixture_prepare(f); /* the root sampled again */
    }
  }
}

/* Restarts bounded by work (improve_kick_share): their particle group
 * steps never pass the share of the work before them, counted the same way;
 * they never make the plan worse than without restarts; a larger share buys
 * more work (or a plan without loss); and the same seed gives the same plan and the same
 * counts (no clock is read). */
static void plan_with_share(fixture_t *f, const rc_model_t *roll, double share, unsigned kicks,
                            unsigned min_kicks, rc_plan_t *plan) {
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 50;
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK; /* replay_loss's */
  cfg.improve_kicks = kicks;
  cfg.improve_kick_share = share;
  cfg.improve_min_kicks = min_kicks;
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, roll, f->arena, f->arena_size, &st);
  assert_non_null(p);
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 4, STANDARD(f), &rng, plan), RC_OK);
}

static void test_kick_share_bounds_the_work(void **state) {
  fixture_t *f = *state;
  use_three_gensets(f);
  advance_standard(f, 4);
  rc_powerchain_t *roll = rc_powerchain_create(&f->scenario.system, RC_DEFAULT_ROLLOUT_PARTICLES);
  const rc_model_t roll_model = rc_powerchain_model(roll);
  static rc_plan_t plain, small, large, again, floored;
  plan_with_share(f, &roll_model, 0.0, 0, 0, &plain);
  plan_with_share(f, &roll_model, 0.05, RC_MAX_IMPROVE_KICKS, 0, &small);
  plan_with_share(f, &roll_model, 0.5, RC_MAX_IMPROVE_KICKS, 0, &large);
  plan_with_share(f, &roll_model, 0.5, RC_MAX_IMPROVE_KICKS, 0, &again);
  const double without = replay_loss(f, plain.plan, 4, STANDARD(f), 0, 0.0);
  assert_true(without > 0.0); /* else no restart would run */
  assert_int_equal(plain.stats.kick_work, 0);
  const rc_plan_t *with_share[] = {&small, &large};
  const double share[] = {0.05, 0.5};
  for (size_t k = 0; k < 2; k++) {
    const rc_planner_stats_t *s = &with_share[k]->stats;
    print_message("share %g: %llu kicks, %llu of %llu particle group steps\n", share[k],
                  (unsigned long long)s->improve_kicks, (unsigned long long)s->kick_work,
                  (unsigned long long)s->work_before_kicks);
    assert_true(s->improve_kicks > 0);
    assert_true(s->kick_work > 0);
    assert_true((double)s->kick_work <= share[k] * (double)s->work_before_kicks);
    /* the same search before the restarts */
    assert_int_equal(s->work_before_kicks, plain.stats.work_before_kicks);
    const double with = replay_loss(f, with_share[k]->plan, 4, STANDARD(f), 0, 0.0);
    assert_true(fabs(with_share[k]->search_return + with) < 1e-12);
    assert_true(with <= without + 1e-12);
  }
  assert_true(large.stats.kick_work > small.stats.kick_work ||
              replay_loss(f, large.plan, 4, STANDARD(f), 0, 0.0) == 0.0);
  assert_memory_equal(again.plan, large.plan, large.steps * sizeof large.plan[0]);
  assert_int_equal(again.stats.kick_work, large.stats.kick_work);
  assert_int_equal(again.stats.improve_kicks, large.stats.improve_kicks);
  assert_true(again.search_return == large.search_return);
  /* A floor of restarts (improve_min_kicks) the small share alone does not
   * reach: exactly that many run, unless the plan loses nothing first or
   * their work would pass the work before them; the share's bound still
   * stops those after them. */
  const unsigned floor = (unsigned)small.stats.improve_kicks + 3;
  plan_with_share(f, &roll_model, 0.05, RC_MAX_IMPROVE_KICKS, floor, &floored);
  const double with_floor = replay_loss(f, floored.plan, 4, STANDARD(f), 0, 0.0);
  print_message("floor %u: %llu kicks, %llu particle group steps\n", floor,
                (unsigned long long)floored.stats.improve_kicks,
                (unsigned long long)floored.stats.kick_work);
  assert_true(floored.stats.improve_kicks == floor || with_floor == 0.0);
  assert_true(floored.stats.kick_work > small.stats.kick_work);
  assert_true(floored.stats.kick_work <= floored.stats.work_before_kicks);
  assert_true(with_floor <= replay_loss(f, small.plan, 4, STANDARD(f), 0, 0.0) + 1e-12);
  assert_true(fabs(floored.search_return + with_floor) < 1e-12);
  rc_powerchain_destroy(roll);
}

/* The deadline on an injected clock of 1 ms a read: the search stops at its
 * first read past the deadline on any machine, so the plan's time is the
 * deadline and a read or two, and the same clock gives the same plan. */
static void test_deadline_is_respected(void **state) {
  fixture_t *f = *state;
  unit_tick_clock_t ticks;
  const rc_clock_t clock = unit_tick_clock(&ticks, 1e-3);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.rollout_particles = PARTICLES;
  cfg.iterations = 0;
  cfg.deadline_ms = 250.0;
  cfg.clock = &clock;
  static rc_plan_t plan, again;
  /* Without the local search, the tree search has the whole deadline. */
  cfg.improve = RC_IMPROVE_NONE;
  plan_once(f, &cfg, f->arena_size, 1, &plan);
  assert_true(plan.stats.deadline_hit);
  assert_true(plan.stats.iterations >= f->scenario.system.configurations);
  assert_true(plan.stats.seconds >= 0.250);
  assert_true(plan.stats.seconds <= 0.252);
  assert_true(plan.chosen >= 0);
  /* the same seed and clock: the same iterations and plan */
  (void)unit_tick_clock(&ticks, 1e-3);
  plan_once(f, &cfg, f->arena_size, 1, &again);
  assert_int_equal(again.stats.iterations, plan.stats.iterations);
  assert_memory_equal(again.plan, plan.plan, plan.steps * sizeof plan.plan[0]);
  /* With it, the tree search stops at its share and the local search may
   * end sooner than the deadline (when nothing improves), never later. */
  cfg.improve = RC_IMPROVE_LOCAL;
  cfg.search_share = 0.5;
  plan_once(f, &cfg, f->arena_size, 1, &plan);
  assert_true(plan.stats.deadline_hit);
  assert_true(plan.stats.seconds >= 0.125);
  assert_true(plan.stats.seconds <= 0.252);
  assert_true(plan.stats.improve_trials + plan.stats.improve_skipped > 0);
  assert_true(plan.chosen >= 0);
}

/* A deadline that passes before any answer exists (before the first plan
 * is finished and the root's children exist): RC_E_DEADLINE, the status
 * the daemon and the simulator turn into the system's fallback. */
static void test_deadline_before_any_answer_is_reported(void **state) {
  fixture_t *f = *state;
  unit_tick_clock_t ticks;
  const rc_clock_t clock = unit_tick_clock(&ticks, 1e-3);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 0);
  cfg.deadline_ms = 0.5; /* the first read after the start is past it */
  cfg.clock = &clock;
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 0, STANDARD(f), &rng, &plan),
                   RC_E_DEADLINE);
  assert_true(plan.stats.deadline_hit);
  assert_true(plan.stats.iterations < f->scenario.system.configurations);
}

/* The real clock, as a vehicle runs it: a 50 ms deadline answers after the
 * deadline, or, on a machine too slow to finish the first plan in 50 ms,
 * with the documented RC_E_DEADLINE. The upper bound is a safety net. */
static void test_deadline_on_the_real_clock_answers_or_falls_back(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 0);
  cfg.deadline_ms = 50.0;
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  const rc_status_t st = rc_planner_plan(p, &f->root, &f->mission, 0, STANDARD(f), &rng, &plan);
  assert_true(st == RC_OK || st == RC_E_DEADLINE);
  assert_true(plan.stats.deadline_hit);
  assert_true(plan.stats.seconds >= 0.050);
  assert_true(plan.stats.seconds < 300.0);
  assert_true(st != RC_OK || plan.chosen >= 0);
}

static void test_change_penalty_keeps_configuration(void **state) {
  fixture_t *f = *state;
  rc_mission_t short_mission = f->mission;
  short_mission.steps = 3; /* no risk in the first steps: only the penalty matters */
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 2000);
  cfg.change_penalty = 1.0;
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 4);
  int previous = -1;
  assert_int_equal(rc_system_configuration_parse(&f->scenario.system, "E1/M1+M2", &previous),
                   RC_OK);
  assert_int_equal(rc_planner_plan(p, &f->root, &short_mission, 0, previous, &rng, &plan), RC_OK);
  for (size_t k = 0; k < plan.steps; k++) {
    assert_int_equal(plan.plan[k], previous);
  }
}


/* Three gensets of different sizes and two motors (21 configurations), the
 * last three steps after 13 of the standard configuration: the planner
 * reaches the exhaustive optimum, at the defaults (subsampled rollouts) and
 * on all particles. */
static void test_three_gensets_plan_is_optimal(void **state) {
  fixture_t *f = *state;
  use_three_gensets(f);
  advance_standard(f, 13);
  const double optimum = exhaustive_optimum(f, 13, 0);
  assert_true(optimum > 0.0);
  for (int full = 0; full < 2; full++) {
    rc_planner_config_t cfg;
    rc_planner_config_default(&cfg, PARTICLES);
    cfg.iterations = 4000;
    if (full) {
      cfg.rollout_particles = PARTICLES;
    }
    rc_powerchain_t *roll = rc_powerchain_create(&f->scenario.system, cfg.rollout_particles);
    const rc_model_t roll_model = rc_powerchain_model(roll);
    rc_status_t st;
    rc_planner_t *p = rc_planner_create(&cfg, &f->model, &roll_model, f->arena, f->arena_size, &st);
    assert_non_null(p);
    static rc_plan_t plan;
    rc_rng_t rng;
    rc_rng_seed(&rng, 3);
    assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 13, STANDARD(f), &rng, &plan),
                     RC_OK);
    print_message("three gensets: optimum %g planned %g\n", optimum, plan.predicted_summed_risk);
    assert_true(fabs(plan.predicted_summed_risk - optimum) < 1e-9);
    rc_powerchain_destroy(roll);
  }
}

/* The same system with configurations forbidden and a unit in maintenance:
 * the plan uses only what each step allows, and is the optimum over that. */
static void test_restricted_plan_is_optimal_and_allowed(void **state) {
  fixture_t *f = *state;
  use_three_gensets(f);
  rc_system_t *sys = &f->scenario.system;
  unsigned char keep[RC_MAX_CONFIGURATIONS];
  for (size_t c = 0; c < sys->configurations; c++) {
    char name[RC_CONFIGURATION_NAME_MAX];
    rc_system_configuration_name(sys, c, name, sizeof name);
    keep[c] = strcmp(name, "G1+G2+G3/M1+M2") != 0 && strcmp(name, "G1+G2/M1") != 0;
  }
  assert_int_equal(rc_system_restrict(sys, keep), RC_OK);
  assert_int_equal(sys->configurations, 19);
  sys->maintenance[rc_system_find_unit(sys, "M2")] = UINT64_C(1) << 14; /* step 15 */
  fixture_prepare(f);
  advance_standard(f, 13); /* G1+G2/M1+M2 now */
  const double optimum = exhaustive_optimum(f, 13, 0);
  assert_true(optimum > 0.0);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 4000);
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 8);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 13, -1, &rng, &plan), RC_OK);
  print_message("restricted: optimum %g planned %g\n", optimum, plan.predicted_summed_risk);
  assert_true(fabs(plan.predicted_summed_risk - optimum) < 1e-9);
  for (size_t k = 0; k < plan.steps; k++) {
    assert_true(rc_system_allowed(sys, (size_t)plan.plan[k], 13 + k));
  }
  assert_false(rc_system_runs(sys, (size_t)plan.plan[1], (size_t)rc_system_find_unit(sys, "M2")));
}


/* A cancel flag set before the search leaves no answer; set while it runs,
 * the search stops within an iteration and answers with its best plan. The
 * flag is set by the injected clock at a fixed read, so the point of the
 * search where it comes is the same on every machine; one more case sets it
 * from another thread, as a daemon's signal handler does. */
typedef struct {
  atomic_int *flag;
  unsigned delay_ms;
} canceller_t;

static void *cancel_later(void *arg) {
  const canceller_t *c = arg;
  struct timespec ts = {.tv_sec = c->delay_ms / 1000, .tv_nsec = (long)(c->delay_ms % 1000) * 1000000L};
  nanosleep(&ts, NULL);
  atomic_store(c->flag, 1);
  return NULL;
}

static void test_cancel_stops_the_search(void **state) {
  fixture_t *f = *state;
  atomic_int flag;
  atomic_init(&flag, 1);
  unit_tick_clock_t ticks;
  const rc_clock_t clock = unit_tick_clock(&ticks, 1e-3);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 0);
  cfg.deadline_ms = 20000.0; /* 20,000 reads: far beyond the cancels */
  cfg.clock = &clock;
  cfg.cancel = &flag;
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 6);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 0, STANDARD(f), &rng, &plan),
                   RC_E_CANCELLED);
  assert_true(plan.stats.cancelled);
  /* In the tree search: the 300th read comes long after the root's children
   * (the first answer), about one read an iteration. */
  atomic_store(&flag, 0);
  (void)unit_tick_clock(&ticks, 1e-3);
  ticks.cancel = &flag;
  ticks.cancel_at = 300;
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 0, STANDARD(f), &rng, &plan), RC_OK);
  assert_true(plan.stats.cancelled);
  assert_false(plan.stats.deadline_hit);
  assert_true(plan.stats.iterations > f->scenario.system.configurations);
  assert_true(unit_tick_reads(&ticks) <= 300 + 3); /* it stopped at the next check */
  assert_true(plan.chosen >= 0);
  /* During the local search (the tree search's share of the deadline long
   * past, restarts running to the deadline): the answer is the best plan so
   * far, and the plan says it was cut short, so a daemon that is stopping
   * can still fall back. */
  cfg.search_share = 0.001; /* 20 reads of tree search, after the root's children */
  p = make_planner(f, &cfg, f->arena_size);
  atomic_store(&flag, 0);
  (void)unit_tick_clock(&ticks, 1e-3);
  ticks.cancel = &flag;
  ticks.cancel_at = 600;
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 0, STANDARD(f), &rng, &plan), RC_OK);
  assert_true(plan.stats.cancelled);
  assert_true(plan.stats.improve_trials > 0);
  assert_true(plan.chosen >= 0);
  /* From another thread on the real clock: whenever it comes, the search
   * stops on it (the deadline, ten minutes, does not end it); before the
   * first answer that is RC_E_CANCELLED, after it the best plan so far. */
  cfg.clock = NULL;
  cfg.deadline_ms = 600000.0;
  cfg.search_share = 0.1;
  p = make_planner(f, &cfg, f->arena_size);
  atomic_store(&flag, 0);
  canceller_t c = {.flag = &flag, .delay_ms = 50};
  pthread_t thread;
  assert_int_equal(pthread_create(&thread, NULL, cancel_later, &c), 0);
  const rc_status_t st = rc_planner_plan(p, &f->root, &f->mission, 0, STANDARD(f), &rng, &plan);
  assert_int_equal(pthread_join(thread, NULL), 0);
  assert_true(st == RC_OK || st == RC_E_CANCELLED);
  assert_true(plan.stats.cancelled);
  assert_false(plan.stats.deadline_hit);
  assert_true(plan.stats.seconds >= 0.050);
  assert_true(st != RC_OK || plan.chosen >= 0);
}

static void test_bad_settings_are_rejected(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t good, cfg;
  rc_planner_config_default(&good, PARTICLES);
  const char *why = NULL;
  assert_int_equal(rc_planner_config_check(&good, &why), RC_OK);

  cfg = good, cfg.iterations = 0, cfg.deadline_ms = 0.0;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
  assert_non_null(why);
  cfg = good, cfg.deadline_ms = -1.0;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
  cfg = good, cfg.rollout_particles = PARTICLES + 1;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
  cfg = good, cfg.particles = RC_MAX_PARTICLES + 1;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
  cfg = good, cfg.exploration = 0.0 / 0.0;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
  cfg = good, cfg.change_penalty = -0.5;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
  cfg = good, cfg.improve_kick_share = -0.1;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
  cfg = good, cfg.improve_kick_share = 0.0 / 0.0;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
  cfg = good, cfg.improve_kick_share = RC_MAX_IMPROVE_KICK_SHARE * 2.0;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
  cfg = good, cfg.improve_min_kicks = RC_MAX_IMPROVE_KICKS + 1;
  assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);

  rc_rollout_policy_t policy;
  assert_int_equal(rc_rollout_policy_parse("bogus", &policy), RC_E_NOT_FOUND);
  assert_int_equal(rc_rollout_policy_parse("feasible", &policy), RC_OK);
  assert_int_equal(policy, RC_ROLLOUT_FEASIBLE);

  rc_status_t st;
  cfg = good, cfg.iterations = 0, cfg.deadline_ms = 0.0;
  assert_null(rc_planner_create(&cfg, &f->model, &f->model, f->arena, f->arena_size, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  /* the rollout workspace must match rollout_particles */
  cfg = good, cfg.rollout_particles = 20;
  assert_null(rc_planner_create(&cfg, &f->model, &f->model, f->arena, f->arena_size, &st));
  assert_int_equal(st, RC_E_SIZE_MISMATCH);

  full_particle_config(&cfg, 100);
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, f->mission.steps,
                                   STANDARD(f), &rng, &plan),
                   RC_E_INVALID_ARG);
  const int invalid = (int)f->scenario.system.configurations;
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 0, invalid, &rng, &plan),
                   RC_E_INVALID_ARG);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_three_step_plan_is_optimal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_most_visited_answer_is_optimal_on_three_steps, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_four_step_plan_is_optimal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_mission_success_plan_is_optimal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_better_than_standard_on_the_whole_mission, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_same_seed_same_plan, setup, teardown),
      cmocka_unit_test_setup_teardown(test_recomputed_states_equal_stored_states, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_safe_group_shortcuts_change_no_plan, setup, teardown),
      cmocka_unit_test_setup_teardown(test_safe_group_shortcuts_shorten_local_search_trials, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_local_search_recalls_group_states_exactly, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_default_subsampled_rollouts_three_steps_optimal, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_default_subsampled_rollouts_four_steps_optimal, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_tiny_arena_still_answers, setup, teardown),
      cmocka_unit_test_setup_teardown(test_deadline_is_respected, setup, teardown),
      cmocka_unit_test_setup_teardown(test_deadline_before_any_answer_is_reported, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_deadline_on_the_real_clock_answers_or_falls_back,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(test_local_search_ends_at_a_local_optimum, setup, teardown),
      cmocka_unit_test_setup_teardown(test_local_search_mission_success_with_penalty, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_local_search_three_gensets, setup, teardown),
      cmocka_unit_test_setup_teardown(test_local_search_exchanges_one_groups_subsets, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_local_search_substitutes_one_groups_subset, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_kicks_never_worsen_the_local_optimum, setup, teardown),
      cmocka_unit_test_setup_teardown(test_restarts_keep_the_return_exact, setup, teardown),
      cmocka_unit_test_setup_teardown(test_kick_share_bounds_the_work, setup, teardown),
      cmocka_unit_test_setup_teardown(test_change_penalty_keeps_configuration, setup, teardown),
      cmocka_unit_test_setup_teardown(test_three_gensets_plan_is_optimal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_restricted_plan_is_optimal_and_allowed, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_cancel_stops_the_search, setup, teardown),
      cmocka_unit_test_setup_teardown(test_bad_settings_are_rejected, setup, teardown),
  };
  const char *only = getenv("RECONF_TEST_FILTER"); /* e.g. "*oracle*", for debugging */
  if (only != NULL) {
    cmocka_set_test_filter(only);
  }
  return cmocka_run_group_tests(tests, NULL, NULL);
}
