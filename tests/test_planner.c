/* MCTSUP planner: exhaustive search is the oracle on short missions; the
 * search is reproducible, lives in its arena, keeps its deadline, rejects
 * bad settings, models, arguments and roots, and reports a failed
 * transition wherever it comes. */
#define _POSIX_C_SOURCE 200809L /* nanosleep */
#include "unit.h"

#include <float.h>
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

/* A planner of cfg in arena_size bytes of the fixture's arena, planning the
 * fixture's root at `step` after the standard configuration with a
 * generator seeded `seed`: the plan's status. */
static rc_status_t plan_at(fixture_t *f, const rc_planner_config_t *cfg, size_t arena_size,
                           size_t step, uint64_t seed, rc_plan_t *plan) {
  rc_planner_config_t c = *cfg;
  rc_planner_t *p = make_planner(f, &c, arena_size);
  rc_rng_t rng;
  rc_rng_seed(&rng, seed);
  return rc_planner_plan(p, &f->root, &f->mission, step, STANDARD(f), &rng, plan);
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
  cfg.exact_sequences = 0; /* the tree search is checked (test_exact.c: the exact solution) */
  static rc_plan_t plan;
  assert_int_equal(plan_at(f, &cfg, f->arena_size, start, 5, &plan), RC_OK);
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
  cfg.exact_sequences = 0; /* the tree search is checked (test_exact.c: the exact solution) */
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
  static rc_plan_t plan;
  assert_int_equal(plan_at(f, &cfg, f->arena_size, 0, 2, &plan), RC_OK);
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
  assert_int_equal(plan_at(f, cfg, arena_size, 8, seed, plan), RC_OK);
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
  advance_standard(f, 8); /* risk ahead: a first plan that lost nothing would be the answer */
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

/* A first plan that loses nothing is an optimum (returns are never
 * positive): the planner answers with it, growing only the root's children
 * (the same with explain on or off, so explain changes no draw); with risk
 * ahead it searches as before. */
static void test_a_lossless_first_plan_is_the_answer(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 10000);
  static rc_plan_t plan;
  plan_once(f, &cfg, f->arena_size, 1, &plan); /* new units at step 8: nothing is short */
  assert_true(plan.stats.first_plan_lossless);
  assert_true(plan.predicted_loss == 0.0 && plan.search_return == 0.0);
  assert_int_equal(plan.stats.iterations, f->scenario.system.configurations);
  assert_int_equal(plan.stats.improve_trials, 0);
  const rc_plan_t quiet = plan;
  assert_true(replay_loss(f, plan.plan, 8, STANDARD(f), 0, 0.0) == 0.0);
  cfg.explain = 1;
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 8, STANDARD(f), &rng, &plan), RC_OK);
  assert_true(plan.stats.first_plan_lossless);
  const size_t allowed = rc_planner_root_alternatives(p, NULL, 0);
  assert_int_equal(plan.stats.iterations, allowed); /* one per root child */
  assert_int_equal(allowed, f->scenario.system.configurations);
  assert_memory_equal(plan.plan, quiet.plan, plan.steps * sizeof plan.plan[0]);
  advance_standard(f, 8);
  cfg.explain = 0;
  plan_once(f, &cfg, f->arena_size, 1, &plan);
  assert_false(plan.stats.first_plan_lossless);
  assert_true(plan.stats.iterations > 0);
  assert_true(plan.predicted_loss > 0.0);
}

/* The tree search ends once stall_iterations iterations in a row have not
 * improved the best sequence: exactly that many after the last
 * improvement, unless the budget ends it first; 0 runs the whole budget. */
static void test_a_stalled_tree_search_ends(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 8);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 10000);
  cfg.improve = RC_IMPROVE_NONE;
  static rc_plan_t plan, full;
  cfg.stall_iterations = 200;
  plan_once(f, &cfg, f->arena_size, 1, &plan);
  assert_true(plan.stats.iterations < 10000);
  assert_int_equal(plan.stats.iterations - plan.stats.tree_improved_at, 200);
  cfg.stall_iterations = 0;
  plan_once(f, &cfg, f->arena_size, 1, &full);
  assert_int_equal(full.stats.iterations, 10000);
  /* the same search up to the stall: it had found what the full one has by then */
  assert_true(full.search_return >= plan.search_return);
  assert_true(full.stats.tree_improved_at >= plan.stats.tree_improved_at);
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
  static rc_plan_t plan;
  assert_int_equal(plan_at(f, &cfg, f->arena_size, 0, 1, &plan), RC_E_DEADLINE);
  assert_true(plan.stats.deadline_hit);
  assert_true(plan.stats.iterations < f->scenario.system.configurations);
}

/* The real clock, as a vehicle runs it: a 50 ms deadline gives an answer
 * (the local search may end before the deadline when nothing is left to
 * improve), or, on a machine too slow to finish the first plan in 50 ms,
 * the documented RC_E_DEADLINE, which comes after the deadline passed. The
 * upper bound is a safety net. */
static void test_deadline_on_the_real_clock_answers_or_falls_back(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 0);
  cfg.deadline_ms = 50.0;
  static rc_plan_t plan;
  const rc_status_t st = plan_at(f, &cfg, f->arena_size, 0, 1, &plan);
  assert_true(st == RC_OK || st == RC_E_DEADLINE);
  assert_true(plan.stats.deadline_hit);
  assert_true(st != RC_E_DEADLINE || plan.stats.seconds >= 0.050);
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
  cfg.stall_iterations = 0; /* the tree search runs until the cancel, not until it stalls */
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
   * stops on it (the deadline, ten minutes, does not end it, and the tree
   * search alone cannot end sooner, as a local search with nothing left to
   * improve could); before the first answer that is RC_E_CANCELLED, after
   * it the best plan so far. */
  cfg.clock = NULL;
  cfg.deadline_ms = 600000.0;
  cfg.improve = RC_IMPROVE_NONE;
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

/* --- A model that can fail ---
 * The fixture's power chain behind the model interface (model.h), every
 * answer passed through, except that the group step numbered fail_at
 * (counted from 1 over every instance sharing `steps`) fails with
 * RC_E_SOLVER, as a CVODE failure inside a transition would; and groups()
 * and configurations() report what the test sets, for models the planner
 * must refuse. Its constraints op is NULL, which model.h allows (no
 * constraints). */
typedef struct {
  rc_model_t inner;
  uint64_t *steps;  /* group steps so far, shared by the tree's and the rollouts' instances */
  uint64_t fail_at; /* 0: never */
  size_t groups, configurations;
} faulty_t;

static const rc_model_t *inner_of(const void *self) { return &((const faulty_t *)self)->inner; }

static size_t f_configurations(const void *self) {
  return ((const faulty_t *)self)->configurations;
}
static int f_fallback(const void *self, size_t step) {
  return inner_of(self)->ops->fallback(inner_of(self)->self, step);
}
static size_t f_allowed(const void *self, size_t step, uint16_t *out) {
  return inner_of(self)->ops->allowed(inner_of(self)->self, step, out);
}
static size_t f_groups(const void *self) { return ((const faulty_t *)self)->groups; }
static size_t f_group_states(const void *self, size_t group, size_t *first_dim) {
  return inner_of(self)->ops->group_states(inner_of(self)->self, group, first_dim);
}
static unsigned f_group_subset(const void *self, size_t config, size_t group) {
  return inner_of(self)->ops->group_subset(inner_of(self)->self, config, group);
}
static unsigned f_group_radix(const void *self, size_t group) {
  return inner_of(self)->ops->group_radix(inner_of(self)->self, group);
}
static rc_status_t f_step_group(void *self, rc_particles_t *set, size_t group, size_t config,
                                const rc_mission_t *mission, size_t step) {
  faulty_t *m = self;
  if (++*m->steps == m->fail_at) {
    return RC_E_SOLVER;
  }
  return m->inner.ops->step_group(m->inner.self, set, group, config, mission, step);
}
static int f_bound_holds(const void *self, const rc_particles_t *root) {
  return inner_of(self)->ops->bound_holds(inner_of(self)->self, root);
}
static int f_group_safe(const void *self, size_t group, size_t config,
                        const rc_mission_t *mission, size_t step) {
  return inner_of(self)->ops->group_safe(inner_of(self)->self, group, config, mission, step);
}
static void f_mark_short(const void *self, const rc_particles_t *set, size_t config,
                         const rc_mission_t *mission, size_t step, unsigned group_mask,
                         unsigned char *is_short) {
  inner_of(self)->ops->mark_short(inner_of(self)->self, set, config, mission, step, group_mask,
                                  is_short);
}
static int f_point_meets(const void *self, const double *state, size_t group, size_t config,
                         const rc_mission_t *mission, size_t step) {
  return inner_of(self)->ops->point_meets(inner_of(self)->self, state, group, config, mission,
                                          step);
}
static double f_point_wear(const void *self, const double *state, const double *param,
                           size_t group, size_t config, const rc_mission_t *mission,
                           size_t step) {
  return inner_of(self)->ops->point_wear(inner_of(self)->self, state, param, group, config,
                                         mission, step);
}
static double f_state_wear(const void *self, size_t dim, double value) {
  return inner_of(self)->ops->state_wear(inner_of(self)->self, dim, value);
}

static const rc_model_ops_t faulty_ops = {
    .configurations = f_configurations,
    .fallback = f_fallback,
    .allowed = f_allowed,
    .groups = f_groups,
    .group_states = f_group_states,
    .group_subset = f_group_subset,
    .group_radix = f_group_radix,
    .step_group = f_step_group,
    .bound_holds = f_bound_holds,
    .group_safe = f_group_safe,
    .mark_short = f_mark_short,
    .point_meets = f_point_meets,
    .point_wear = f_point_wear,
    .state_wear = f_state_wear,
    .constraints = NULL,
};

/* `inner` behind the faulty interface, counting its steps into *steps. */
static rc_model_t faulty_model(faulty_t *m, const rc_model_t *inner, uint64_t *steps) {
  *m = (faulty_t){.inner = *inner,
                  .steps = steps,
                  .groups = inner->ops->groups(inner->self),
                  .configurations = inner->ops->configurations(inner->self)};
  rc_model_t out = *inner;
  out.ops = &faulty_ops;
  out.self = m;
  return out;
}

/* A planner for `cfg` in `arena_size` bytes of the fixture's arena,
 * planning from step `start`, on the faulty model (or, with `wrap` 0, on
 * the power chain itself); the rollouts on an instance of their own when
 * they use fewer particles. */
typedef struct {
  fixture_t *f;
  size_t start;
  rc_powerchain_t *roll;
  faulty_t tree, rollout;
  uint64_t steps;
  rc_planner_t *planner;
} faulty_planner_t;

static void faulty_planner_init(faulty_planner_t *fp, fixture_t *f,
                                const rc_planner_config_t *cfg, size_t arena_size, size_t start,
                                int wrap) {
  memset(fp, 0, sizeof *fp);
  fp->f = f;
  fp->start = start;
  rc_model_t tree = f->model, rollout = f->model;
  if (cfg->rollout_particles < cfg->particles) {
    fp->roll = rc_powerchain_create(&f->scenario.system, cfg->rollout_particles);
    assert_non_null(fp->roll);
    rollout = rc_powerchain_model(fp->roll);
  }
  if (wrap) {
    tree = faulty_model(&fp->tree, &tree, &fp->steps);
    rollout = faulty_model(&fp->rollout, &rollout, &fp->steps);
  }
  rc_status_t st;
  fp->planner = rc_planner_create(cfg, &tree, &rollout, f->arena, arena_size, &st);
  assert_int_equal(st, RC_OK);
}

/* One plan with the group step numbered fail_at failing (0: none); the
 * steps it made are left in fp->steps. */
static rc_status_t faulty_plan(faulty_planner_t *fp, uint64_t fail_at, rc_plan_t *plan) {
  fp->steps = 0;
  fp->tree.fail_at = fp->rollout.fail_at = fail_at;
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  return rc_planner_plan(fp->planner, &fp->f->root, &fp->f->mission, fp->start, STANDARD(fp->f),
                         &rng, plan);
}

/* A transition that fails anywhere in a plan (the first plan, the tree,
 * the rollouts, the local search and its restarts, the answer's replay,
 * the alternatives' replays) is reported as RC_E_SOLVER, never swallowed,
 * and nothing more is stepped after it: each group step of a whole plan
 * fails in turn. Without failures the faulty model plans exactly as the
 * power chain, and after them the same planner still does. */
static void check_every_failing_step_is_reported(fixture_t *f, const rc_planner_config_t *cfg,
                                                 size_t arena_size, size_t start) {
  advance_standard(f, start);
  static rc_plan_t plain, clean, plan;
  faulty_planner_t fp;
  faulty_planner_init(&fp, f, cfg, arena_size, start, 0);
  assert_int_equal(faulty_plan(&fp, 0, &plain), RC_OK);
  rc_powerchain_destroy(fp.roll);
  faulty_planner_init(&fp, f, cfg, arena_size, start, 1);
  assert_int_equal(faulty_plan(&fp, 0, &clean), RC_OK);
  assert_same_plan(&plain, &clean);
  const uint64_t total = fp.steps;
  assert_true(total > 0);
  for (uint64_t k = 1; k <= total; k++) {
    if (faulty_plan(&fp, k, &plan) != RC_E_SOLVER) {
      fail_msg("group step %llu of %llu failed, the plan did not say so",
               (unsigned long long)k, (unsigned long long)total);
    }
    assert_int_equal(fp.steps, k);
  }
  assert_int_equal(faulty_plan(&fp, 0, &plan), RC_OK);
  assert_same_plan(&clean, &plan);
  rc_powerchain_destroy(fp.roll);
}

/* At the defaults (subsampled rollouts with exact replays, the greedy
 * first plan, the local search and a few restarts), from four steps before
 * the end, where the restarts step states their store has not kept (from
 * three it holds every one). */
static void test_a_failing_transition_anywhere_is_reported(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 12;
  cfg.improve_kicks = 2;
  cfg.improve_kick_share = 0.0; /* a count of restarts */
  check_every_failing_step_is_reported(f, &cfg, f->arena_size, 12);
}

/* In the smallest arena nodes keep no states: every descent recomputes
 * them from the root, and so do rollouts from a full arena. Uniform
 * rollouts need the engines' states, which the tree computes only where a
 * step needs them (lazily); the most-visited answer, explained (a replay of
 * each alternative). The failures then come in recomputations and in the
 * explanation too. */
static void test_a_failing_transition_in_a_recomputation_is_reported(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 15; /* the root's nine children, then six from a full arena */
  cfg.rollout = RC_ROLLOUT_UNIFORM;
  cfg.answer = RC_ANSWER_MOST_VISITED;
  cfg.explain = 1;
  check_every_failing_step_is_reported(f, &cfg, rc_planner_min_bytes(&cfg, &f->model), 13);
}

/* --- Refusals ---
 * Every setting rc_planner_config_check refuses, with the reason it gives:
 * a caller (reconfd's config, reconf-sim's flags) shows that reason, so
 * each must name what is wrong. */
typedef struct {
  void (*spoil)(rc_planner_config_t *);
  const char *reason; /* a word the reason must contain */
} bad_setting_t;

static void no_particles(rc_planner_config_t *c) { c->particles = 0; }
static void no_rollout_particles(rc_planner_config_t *c) { c->rollout_particles = 0; }
static void endless_deadline(rc_planner_config_t *c) { c->deadline_ms = INFINITY; }
static void clock_without_time(rc_planner_config_t *c) {
  static const rc_clock_t broken = {.now_s = NULL, .ctx = NULL};
  c->clock = &broken;
}
static void negative_exploration(rc_planner_config_t *c) { c->exploration = -1.0; }
static void undefined_margin(rc_planner_config_t *c) { c->exact_margin = NAN; }
static void negative_margin(rc_planner_config_t *c) { c->exact_margin = -0.1; }
static void undefined_penalty(rc_planner_config_t *c) { c->change_penalty = NAN; }
static void unknown_rollout(rc_planner_config_t *c) { c->rollout = RC_ROLLOUT_POLICIES; }
static void unknown_answer(rc_planner_config_t *c) { c->answer = (rc_answer_t)2; }
static void unknown_objective(rc_planner_config_t *c) {
  c->objective = (rc_objective_t)RC_OBJECTIVES;
}
static void unknown_improvement(rc_planner_config_t *c) { c->improve = (rc_improve_t)2; }
static void undefined_share(rc_planner_config_t *c) { c->search_share = NAN; }
static void no_share(rc_planner_config_t *c) { c->search_share = 0.0; }
static void more_than_all(rc_planner_config_t *c) { c->search_share = 1.5; }
static void too_many_kicks(rc_planner_config_t *c) { c->improve_kicks = RC_MAX_IMPROVE_KICKS + 1; }

static void test_each_bad_setting_is_refused_with_its_reason(void **state) {
  fixture_t *f = *state;
  const bad_setting_t bad[] = {
      {no_particles, "particles"},
      {no_rollout_particles, "rollout particles"},
      {endless_deadline, "deadline"},
      {clock_without_time, "clock"},
      {negative_exploration, "exploration"},
      {undefined_margin, "margin"},
      {negative_margin, "margin"},
      {undefined_penalty, "penalty"},
      {unknown_rollout, "rollout policy"},
      {unknown_answer, "answer"},
      {unknown_objective, "objective"},
      {unknown_improvement, "improvement"},
      {undefined_share, "share"},
      {no_share, "share"},
      {more_than_all, "share"},
      {too_many_kicks, "kicks"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    rc_planner_config_t cfg;
    rc_planner_config_default(&cfg, PARTICLES);
    bad[k].spoil(&cfg);
    const char *why = NULL;
    assert_int_equal(rc_planner_config_check(&cfg, &why), RC_E_INVALID_ARG);
    assert_non_null(why);
    if (strstr(why, bad[k].reason) == NULL) {
      fail_msg("setting %zu refused as \"%s\", which does not name the %s", k, why,
               bad[k].reason);
    }
    /* nothing to lay out for it either */
    assert_int_equal(rc_planner_min_bytes(&cfg, &f->model), 0);
  }
  const char *why = NULL;
  assert_int_equal(rc_planner_config_check(NULL, &why), RC_E_INVALID_ARG);
  assert_string_equal(why, "no configuration");
}

/* Models the planner cannot lay out: NULL, without functions, with more
 * dimensions, groups or configurations than it has room for, or none. The
 * groups and configurations are the faulty model's lies. Each is refused
 * with RC_E_INVALID_ARG as the tree's model and as the rollouts', and has
 * no size. */
static void check_unusable_model(fixture_t *f, const rc_model_t *bad) {
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 10);
  rc_status_t st = RC_OK;
  assert_null(rc_planner_create(&cfg, bad, &f->model, f->arena, f->arena_size, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  st = RC_OK;
  assert_null(rc_planner_create(&cfg, &f->model, bad, f->arena, f->arena_size, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  assert_int_equal(rc_planner_min_bytes(&cfg, bad), 0);
}

static void test_models_the_planner_cannot_lay_out_are_refused(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 10);
  assert_int_equal(rc_planner_min_bytes(&cfg, NULL), 0);
  rc_model_t bad = f->model;
  bad.ops = NULL;
  check_unusable_model(f, &bad);
  bad = f->model;
  bad.state_dim = RC_MAX_STATE_DIM + 1;
  check_unusable_model(f, &bad);
  bad = f->model;
  bad.param_dim = RC_MAX_PARAM_DIM + 1;
  check_unusable_model(f, &bad);
  uint64_t steps = 0;
  faulty_t lying;
  const size_t lies[][2] = {{0, 9}, {RC_MAX_GROUPS + 1, 9}, {2, 0}, {2, RC_MAX_CONFIGURATIONS + 1}};
  for (size_t k = 0; k < sizeof lies / sizeof lies[0]; k++) {
    bad = faulty_model(&lying, &f->model, &steps);
    lying.groups = lies[k][0];
    lying.configurations = lies[k][1];
    check_unusable_model(f, &bad);
  }
  rc_status_t st = RC_OK;
  assert_null(rc_planner_create(&cfg, &f->model, &f->model, NULL, f->arena_size, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
}

/* Models that do not fit the configuration or each other: the tree's of
 * another particle count, rollouts' of other dimensions. */
static void test_models_of_the_wrong_size_are_refused(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 10);
  rc_model_t other = f->model;
  other.particles = PARTICLES / 2;
  rc_status_t st = RC_OK;
  assert_null(rc_planner_create(&cfg, &other, &f->model, f->arena, f->arena_size, &st));
  assert_int_equal(st, RC_E_SIZE_MISMATCH);
  other = f->model;
  other.state_dim -= 1;
  st = RC_OK;
  assert_null(rc_planner_create(&cfg, &f->model, &other, f->arena, f->arena_size, &st));
  assert_int_equal(st, RC_E_SIZE_MISMATCH);
  other = f->model;
  other.param_dim -= 1;
  st = RC_OK;
  assert_null(rc_planner_create(&cfg, &f->model, &other, f->arena, f->arena_size, &st));
  assert_int_equal(st, RC_E_SIZE_MISMATCH);
}

/* A set of PARTICLES particles of the given dimensions (prior values are
 * not needed: it is refused before it is read). */
static void *odd_set(rc_particles_t *set, size_t state_dim, size_t param_dim) {
  const size_t bytes = rc_particles_bytes_dims(state_dim, param_dim, PARTICLES);
  void *mem = calloc(1, bytes);
  assert_non_null(mem);
  assert_int_equal(rc_particles_init_dims(set, state_dim, param_dim, PARTICLES, mem, bytes), RC_OK);
  set->count = PARTICLES;
  rc_particles_set_uniform_weights(set);
  return mem;
}

/* rc_planner_plan's arguments, each wrong in turn: NULL pointers, a
 * mission longer than a plan holds, roots of another size. None of them
 * touches the planner, which then plans as if they had not come. */
static void test_bad_plan_arguments_are_refused(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 20);
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  static rc_plan_t plan, before;
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 8, STANDARD(f), &rng, &before),
                   RC_OK);
  const rc_mission_t *m = &f->mission;
  assert_int_equal(rc_planner_plan(NULL, &f->root, m, 8, -1, &rng, &plan), RC_E_INVALID_ARG);
  assert_int_equal(rc_planner_plan(p, NULL, m, 8, -1, &rng, &plan), RC_E_INVALID_ARG);
  assert_int_equal(rc_planner_plan(p, &f->root, NULL, 8, -1, &rng, &plan), RC_E_INVALID_ARG);
  assert_int_equal(rc_planner_plan(p, &f->root, m, 8, -1, NULL, &plan), RC_E_INVALID_ARG);
  assert_int_equal(rc_planner_plan(p, &f->root, m, 8, -1, &rng, NULL), RC_E_INVALID_ARG);
  static rc_mission_t longer;
  longer = f->mission;
  longer.steps = RC_MAX_STEPS + 1;
  assert_int_equal(rc_planner_plan(p, &f->root, &longer, 8, -1, &rng, &plan), RC_E_INVALID_ARG);
  rc_particles_t fewer = f->root;
  fewer.count = PARTICLES - 1;
  assert_int_equal(rc_planner_plan(p, &fewer, m, 8, -1, &rng, &plan), RC_E_SIZE_MISMATCH);
  const size_t dims[2][2] = {{f->root.state_dim - 1, f->root.param_dim},
                             {f->root.state_dim, f->root.param_dim - 1}};
  for (size_t k = 0; k < 2; k++) {
    rc_particles_t odd;
    void *mem = odd_set(&odd, dims[k][0], dims[k][1]);
    assert_int_equal(rc_planner_plan(p, &odd, m, 8, -1, &rng, &plan), RC_E_SIZE_MISMATCH);
    free(mem);
  }
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_planner_plan(p, &f->root, m, 8, STANDARD(f), &rng, &plan), RC_OK);
  assert_same_plan(&before, &plan);
}

/* Weights the planner cannot plan with: all zero, one negative, one NaN,
 * two so large that their sum is infinite. RC_E_INVALID_ARG, as the LCM
 * adapter refuses them (messages.h). Before that check the planner took
 * them, and the rollouts' resampling refused them deep in the search: an
 * assert in a debug build, rollouts from stale particles otherwise. */
static void spoil_weights(rc_particles_t *set, size_t how) {
  const double spoilt[] = {0.0, -1.0 / PARTICLES, NAN, DBL_MAX};
  for (size_t i = 0; i < PARTICLES; i++) {
    set->weight[i] = how == 0 ? 0.0 : 1.0 / PARTICLES;
  }
  set->weight[PARTICLES / 2] = spoilt[how];
  set->weight[PARTICLES / 2 + 1] = how == 3 ? DBL_MAX : set->weight[PARTICLES / 2 + 1];
}

static void test_weights_that_are_no_distribution_are_refused(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES); /* rollouts resample the root */
  cfg.iterations = 20;
  rc_powerchain_t *roll = rc_powerchain_create(&f->scenario.system, cfg.rollout_particles);
  const rc_model_t roll_model = rc_powerchain_model(roll);
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, &roll_model, f->arena, f->arena_size, &st);
  assert_non_null(p);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  for (size_t how = 0; how < 4; how++) {
    spoil_weights(&f->root, how);
    assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 8, -1, &rng, &plan),
                     RC_E_INVALID_ARG);
  }
  rc_particles_set_uniform_weights(&f->root);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 8, -1, &rng, &plan), RC_OK);
  rc_powerchain_destroy(roll);
}

/* rc_planner_set_history refuses what it cannot keep. */
static void test_a_history_the_planner_cannot_keep_is_refused(void **state) {
  fixture_t *f = *state;
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 10);
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  rc_history_t h;
  rc_history_start(&h, STANDARD(f));
  assert_int_equal(rc_planner_set_history(NULL, &h), RC_E_INVALID_ARG);
  assert_int_equal(rc_planner_set_history(p, NULL), RC_E_INVALID_ARG);
  rc_history_start(&h, (int)f->scenario.system.configurations);
  assert_int_equal(rc_planner_set_history(p, &h), RC_E_INVALID_ARG);
  rc_history_start(&h, STANDARD(f));
  assert_int_equal(rc_planner_set_history(p, &h), RC_OK);
}

/* A remaining step that allows no configuration (both motors out of
 * service on the last step; the scenario parser refuses such a system, the
 * API does not) is refused with RC_E_INVALID_ARG, and the refusal leaves
 * the planner as it was: the mission cut before that step then plans as on
 * a fresh planner. */
static void test_a_step_that_allows_nothing_is_refused(void **state) {
  fixture_t *f = *state;
  use_three_gensets(f);
  rc_system_t *sys = &f->scenario.system;
  const uint64_t last = UINT64_C(1) << 15;
  sys->maintenance[rc_system_find_unit(sys, "M1")] = last;
  sys->maintenance[rc_system_find_unit(sys, "M2")] = last;
  fixture_prepare(f);
  advance_standard(f, 12);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 50);
  static rc_plan_t plan, fresh;
  rc_mission_t shorter = f->mission;
  shorter.steps = 15;
  rc_rng_t rng;
  rc_rng_seed(&rng, 8);
  assert_int_equal(rc_planner_plan(make_planner(f, &cfg, f->arena_size), &f->root, &shorter, 12,
                                   -1, &rng, &fresh),
                   RC_OK);
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 12, -1, &rng, &plan),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 15, -1, &rng, &plan),
                   RC_E_INVALID_ARG);
  rc_rng_seed(&rng, 8);
  assert_int_equal(rc_planner_plan(p, &f->root, &shorter, 12, -1, &rng, &plan), RC_OK);
  assert_same_plan(&fresh, &plan);
}

/* The plan is the library's greedy baseline (greedy.h) step by step from
 * `start`: each step the least risk, ties to the least added degradation. */
static void check_is_the_greedy_baseline(fixture_t *f, const rc_plan_t *plan, size_t start) {
  const rc_system_t *sys = &f->scenario.system;
  fixture_set_t set, scratch;
  fixture_set(&set, sys, PARTICLES, PARTICLES);
  fixture_set(&scratch, sys, PARTICLES, PARTICLES);
  assert_int_equal(rc_particles_copy(&set.set, &f->root), RC_OK);
  for (size_t t = start; t < f->mission.steps; t++) {
    int c = -1;
    assert_int_equal(rc_greedy_choose(f->prop, &set.set, &f->mission.demand[t], t, &scratch.set,
                                      &c, NULL),
                     RC_OK);
    assert_int_equal(plan->plan[t - start], c);
    assert_int_equal(
        rc_powerchain_transition(f->prop, &set.set, &set.set, (size_t)c, &f->mission.demand[t]),
        RC_OK);
  }
  fixture_set_free(&set);
  fixture_set_free(&scratch);
}

/* --- Deadlines between the first plan and the root's children --- */

/* A deadline that passes after the greedy first plan but before the root
 * has its children (the tick clock: a read at the start, one for each of
 * the greedy plan's three steps, the next, in the fallback's replay, past
 * it): the answer is the greedy plan, the library's greedy baseline step by
 * step, with no iteration run, and the explanation says that no
 * alternative was searched. */
static void test_a_deadline_before_the_root_s_children_answers_with_the_first_plan(void **state) {
  fixture_t *f = *state;
  const size_t start = 13, horizon = f->mission.steps - start;
  advance_standard(f, start);
  unit_tick_clock_t ticks;
  const rc_clock_t clock = unit_tick_clock(&ticks, 1e-3);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 0);
  cfg.deadline_ms = (double)horizon + 0.5; /* in ms: reads 2..4 before it, read 5 past it */
  cfg.clock = &clock;
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK; /* the greedy baseline's */
  cfg.explain = 1;
  rc_planner_t *p = make_planner(f, &cfg, f->arena_size);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, start, STANDARD(f), &rng, &plan),
                   RC_OK);
  assert_true(plan.stats.deadline_hit);
  assert_int_equal(plan.stats.iterations, 0);
  assert_int_equal(plan.stats.nodes, 1);
  check_is_the_greedy_baseline(f, &plan, start);
  rc_alternative_t alt[RC_MAX_CONFIGURATIONS];
  const size_t n = rc_planner_root_alternatives(p, alt, RC_MAX_CONFIGURATIONS);
  assert_int_equal(n, f->scenario.system.configurations);
  for (size_t k = 0; k < n; k++) {
    assert_int_equal(alt[k].visits, 0);
    assert_true(isnan(alt[k].value));
    assert_int_equal(alt[k].chosen, alt[k].configuration == plan.chosen);
    assert_true(alt[k].chosen ? alt[k].continuation_risk == plan.predicted_summed_risk
                              : isnan(alt[k].continuation_risk));
  }
}

/* With the most-visited answer nothing follows the tree search, so it has
 * the whole deadline, not search_share of it (0.1 by default, which the
 * local search would have shared), though the local search is configured. */
static void test_the_most_visited_answer_searches_the_whole_deadline(void **state) {
  fixture_t *f = *state;
  unit_tick_clock_t ticks;
  const rc_clock_t clock = unit_tick_clock(&ticks, 1e-3);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 0;
  cfg.deadline_ms = 100.0;
  cfg.clock = &clock;
  cfg.answer = RC_ANSWER_MOST_VISITED;
  assert_int_equal(cfg.improve, RC_IMPROVE_LOCAL);
  rc_powerchain_t *roll = rc_powerchain_create(&f->scenario.system, cfg.rollout_particles);
  const rc_model_t roll_model = rc_powerchain_model(roll);
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, &roll_model, f->arena, f->arena_size, &st);
  assert_non_null(p);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 8, STANDARD(f), &rng, &plan), RC_OK);
  assert_true(plan.stats.deadline_hit);
  assert_true(plan.stats.seconds >= 0.100);
  /* about one read an iteration: far more than a tenth of the deadline's */
  assert_true(plan.stats.iterations > 50);
  assert_int_equal(plan.stats.improve_trials, 0);
  assert_int_equal(plan.stats.exact_replays, 0); /* only the best-sequence answer needs them */
  rc_powerchain_destroy(roll);
}

/* Under a deadline alone the tree search gets search_share of it (0.1);
 * with an iteration budget too, at least half: the iterations bound the
 * tree already and the deadline is a safety bound, which must not cut a
 * tree the budget would let finish. On a clock of 1 ms a read. */
static void test_with_an_iteration_budget_the_tree_gets_half_the_deadline(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 8); /* a root with losses ahead: the tree runs */
  uint64_t iterations[2];
  for (int k = 0; k < 2; k++) {
    unit_tick_clock_t ticks;
    const rc_clock_t clock = unit_tick_clock(&ticks, 1e-3);
    rc_planner_config_t cfg;
    rc_planner_config_default(&cfg, PARTICLES);
    cfg.rollout_particles = PARTICLES;
    cfg.iterations = k == 0 ? 0 : 1000000;
    cfg.stall_iterations = 0;
    cfg.deadline_ms = 400.0;
    cfg.clock = &clock;
    static rc_plan_t plan;
    assert_int_equal(plan_at(f, &cfg, f->arena_size, 8, 1, &plan), RC_OK);
    assert_true(plan.stats.deadline_hit);
    iterations[k] = plan.stats.iterations;
  }
  print_message("tree iterations: deadline alone %llu, with a budget %llu\n",
                (unsigned long long)iterations[0], (unsigned long long)iterations[1]);
  assert_true(iterations[0] > 0);
  assert_true(iterations[1] > 3 * iterations[0]);
}

/* --- Systems and roots the shortcuts and keys must handle --- */

/* A root with one engine past its largest leak area lies outside the bound
 * behind the safe-group shortcuts (the model's bound_holds): the planner
 * must plan without them, exactly as with skip_safe_groups off, with the
 * same group steps. */
static void test_a_root_outside_the_bound_plans_without_the_shortcuts(void **state) {
  fixture_t *f = *state;
  advance_standard(f, 8);
  const rc_unit_t *e1 = &f->scenario.system.unit[0];
  f->root.state[e1->state_dim][PARTICLES - 1] = 1.5 * BOOST(*e1).engine.max_leak_area_m2;
  assert_false(f->model.ops->bound_holds(f->model.self, &f->root));
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 40);
  static rc_plan_t with, without;
  plan_once(f, &cfg, f->arena_size, 5, &with);
  cfg.skip_safe_groups = 0;
  plan_once(f, &cfg, f->arena_size, 5, &without);
  assert_same_plan(&with, &without);
  assert_int_equal(with.stats.rollout_skipped_groups, 0);
  assert_int_equal(with.stats.group_steps, without.stats.group_steps);
}

/* The fixture's system replaced by `groups` groups of `spec`, on the
 * default mission. */
static void use_system(fixture_t *f, size_t groups, const fixture_group_t *spec) {
  fixture_build(&f->scenario.system, groups, spec);
  fixture_prepare(f);
}

/* Three small gensets and no motors: one group, whose states every move
 * changes (the local search has no other group to exchange, the improver
 * no group exchange to try). The plan is the exhaustive optimum, which
 * has risk to minimise. */
static void test_a_system_of_one_group_plans_the_optimum(void **state) {
  fixture_t *f = *state;
  const fixture_group_t gensets = {.name = "genset",
                                   .kind = &rc_kind_boost_leak,
                                   .units = 3,
                                   .unit = {"G1", "G2", "G3"},
                                   .rated_kw = {30.0, 30.0, 25.0}};
  use_system(f, 1, &gensets);
  assert_int_equal(f->scenario.system.configurations, 7);
  check_planner_matches_oracle(state, 13, 400, RC_OBJECTIVE_SUMMED_RISK,
                               RC_ANSWER_BEST_SEQUENCE);
}

/* Engines, motors and a second pair of motors (a second shaft): three
 * groups, so that an exchange of one group's subsets between two steps can
 * meet a group both steps run alike. The local search still ends at a
 * local optimum of every move. */
static void test_local_search_three_groups(void **state) {
  fixture_t *f = *state;
  const fixture_group_t spec[3] = {
      {.name = "engine", .kind = &rc_kind_boost_leak, .units = 2, .unit = {"E1", "E2"}},
      {.name = "motor", .kind = &rc_kind_eccentricity, .units = 2, .unit = {"M1", "M2"}},
      {.name = "aft", .kind = &rc_kind_eccentricity, .units = 2, .unit = {"A1", "A2"}},
  };
  use_system(f, 3, spec);
  assert_int_equal(f->scenario.system.configurations, 27);
  check_local_optimum(f, 12, 0, 0.0);
}

/* The summed risk with a change penalty: the local search may no longer
 * skip moves on groups never short (a change costs even there). */
static void test_local_search_summed_risk_with_penalty(void **state) {
  check_local_optimum(*state, 12, 0, 0.01);
}

/* Eight gensets in one group: a group's history is a base-256 number, so a
 * key names histories only up to depth 7 (planner.c, keyed_depth_for) and
 * deeper nodes get keys of their own. The system keeps two configurations
 * (all units, all but G8) and G8 is out of service on the first nine of
 * twelve steps: the tree is a chain to depth 9, then branches. Sharing
 * group states or not, the search is the same, and its value of the
 * answer is exactly the answer's replayed risk. */
static void use_eight_gensets(fixture_t *f) {
  fixture_group_t spec[2] = {
      {.name = "genset", .kind = &rc_kind_boost_leak, .units = 8,
       .unit = {"G1", "G2", "G3", "G4", "G5", "G6", "G7", "G8"}},
      {.name = "motor", .kind = &rc_kind_eccentricity, .units = 2, .unit = {"M1", "M2"}},
  };
  for (size_t k = 0; k < 8; k++) {
    spec[0].rated_kw[k] = 9.0; /* small: the plans carry risk */
  }
  rc_system_t *sys = &f->scenario.system;
  fixture_build(sys, 2, spec);
  unsigned char keep[RC_MAX_CONFIGURATIONS] = {0};
  keep[fixture_config(sys, "G1+G2+G3+G4+G5+G6+G7+G8/M1+M2")] = 1;
  keep[fixture_config(sys, "G1+G2+G3+G4+G5+G6+G7/M1+M2")] = 1;
  assert_int_equal(rc_system_restrict(sys, keep), RC_OK);
  sys->maintenance[rc_system_find_unit(sys, "G8")] = (UINT64_C(1) << 9) - 1;
  fixture_prepare(f);
  f->mission.steps = 12;
  /* Eight leak integrations a step: the fixed-step integrator keeps the
   * test short (its states are as deterministic as CVODE's). */
  assert_int_equal(rc_powerchain_set_integrator(f->prop, RC_INTEGRATOR_RK4, 4), RC_OK);
}

static void test_histories_deeper_than_a_key_keep_exact_states(void **state) {
  fixture_t *f = *state;
  use_eight_gensets(f);
  rc_planner_config_t cfg;
  full_particle_config(&cfg, 40);
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK;
  cfg.improve = RC_IMPROVE_NONE; /* the tree's states are what is checked */
  cfg.exact_sequences = 0;        /* (the steps allow few sequences) */
  static rc_plan_t shared, own;
  rc_rng_t rng;
  rc_rng_seed(&rng, 2);
  assert_int_equal(rc_planner_plan(make_planner(f, &cfg, f->arena_size), &f->root, &f->mission, 0,
                                   -1, &rng, &shared),
                   RC_OK);
  /* the whole tree: the root, the chain of nine, 2 + 4 + 8 branching */
  assert_int_equal(shared.stats.nodes, 1 + 9 + 14);
  cfg.share_group_states = 0;
  rc_rng_seed(&rng, 2);
  assert_int_equal(rc_planner_plan(make_planner(f, &cfg, f->arena_size), &f->root, &f->mission, 0,
                                   -1, &rng, &own),
                   RC_OK);
  assert_same_plan(&shared, &own);
  print_message("eight gensets: summed risk %g\n", shared.predicted_summed_risk);
  assert_true(shared.predicted_summed_risk > 0.0);
  assert_true(fabs(shared.search_return + shared.predicted_summed_risk) < 1e-12);
}

/* The arena the planner lives in (arena.h): without memory it holds
 * nothing; when what is left is shorter than an alignment's padding, none
 * of it is there at that alignment. */
static void test_an_arena_holds_no_more_than_its_memory(void **state) {
  (void)state;
  rc_arena_t arena;
  rc_arena_init(&arena, NULL, 4096);
  assert_int_equal(rc_arena_remaining(&arena, 8), 0);
  assert_null(rc_arena_alloc(&arena, 1, 8));
  static unsigned char mem[64] __attribute__((aligned(64)));
  rc_arena_init(&arena, mem, sizeof mem);
  assert_non_null(rc_arena_alloc(&arena, 60, 1));
  assert_int_equal(rc_arena_remaining(&arena, 4), 4);
  assert_int_equal(rc_arena_remaining(&arena, 64), 0);
  assert_null(rc_arena_alloc(&arena, 1, 64));
}

/* --- Rollout policies (rollout.h) --- */

static void test_rollout_policy_names_round_trip(void **state) {
  (void)state;
  for (int k = 0; k < RC_ROLLOUT_POLICIES; k++) {
    rc_rollout_policy_t policy = RC_ROLLOUT_POLICIES;
    assert_int_equal(rc_rollout_policy_parse(rc_rollout_policy_name((rc_rollout_policy_t)k),
                                             &policy),
                     RC_OK);
    assert_int_equal(policy, k);
  }
  assert_string_equal(rc_rollout_policy_name(RC_ROLLOUT_POLICIES), "?");
  rc_rollout_policy_t policy;
  assert_int_equal(rc_rollout_policy_parse(NULL, &policy), RC_E_INVALID_ARG);
  assert_int_equal(rc_rollout_policy_parse("uniform", NULL), RC_E_INVALID_ARG);
}

/* A step whose engines cannot fall short with both running, where no
 * allowed configuration runs both (E2 in maintenance, say): the balanced
 * policy has no candidate, so it takes the model's fallback and needs the
 * engines' states after all. A value past the policies chooses as the
 * standard policy does, and no steps leave no group out. */
static void test_balanced_rollouts_without_a_candidate_fall_back(void **state) {
  fixture_t *f = *state;
  const rc_system_t *sys = &f->scenario.system;
  const uint16_t allowed[2] = {(uint16_t)fixture_config(sys, "E1/M1+M2"),
                               (uint16_t)fixture_config(sys, "E1/M2")};
  uint16_t candidates[2];
  double point[RC_MAX_STATE_DIM] = {0.0}, param[RC_MAX_PARAM_DIM] = {0.0};
  rc_rollout_view_t view = {.model = &f->model,
                            .mission = &f->mission,
                            .step = 0,
                            .allowed = allowed,
                            .allowed_count = 2,
                            .safe_all = 1u, /* the engines */
                            .candidates = candidates,
                            .state = point,
                            .param = param};
  view.candidate_count = rc_rollout_candidates(&view, candidates);
  assert_int_equal(view.candidate_count, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  const int fallback = f->model.ops->fallback(f->model.self, 0);
  assert_int_equal(rc_rollout_choose(RC_ROLLOUT_BALANCED, &view, &rng), fallback);
  assert_int_equal(rc_rollout_unneeded_groups(RC_ROLLOUT_BALANCED, &view, 1), 0u);
  assert_int_equal(rc_rollout_choose(RC_ROLLOUT_POLICIES, &view, &rng), fallback);
  assert_int_equal(rc_rollout_choose(RC_ROLLOUT_POLICIES + 1, &view, &rng), fallback);
  assert_int_equal(rc_rollout_unneeded_groups(RC_ROLLOUT_STANDARD, &view, 0), 0u);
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
      cmocka_unit_test_setup_teardown(test_a_lossless_first_plan_is_the_answer, setup, teardown),
      cmocka_unit_test_setup_teardown(test_a_stalled_tree_search_ends, setup, teardown),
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
      cmocka_unit_test_setup_teardown(test_a_failing_transition_anywhere_is_reported, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_a_failing_transition_in_a_recomputation_is_reported,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(test_each_bad_setting_is_refused_with_its_reason, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_models_the_planner_cannot_lay_out_are_refused, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_models_of_the_wrong_size_are_refused, setup, teardown),
      cmocka_unit_test_setup_teardown(test_bad_plan_arguments_are_refused, setup, teardown),
      cmocka_unit_test_setup_teardown(test_weights_that_are_no_distribution_are_refused, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_a_history_the_planner_cannot_keep_is_refused, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_a_step_that_allows_nothing_is_refused, setup, teardown),
      cmocka_unit_test_setup_teardown(
          test_a_deadline_before_the_root_s_children_answers_with_the_first_plan, setup, teardown),
      cmocka_unit_test_setup_teardown(test_with_an_iteration_budget_the_tree_gets_half_the_deadline,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(test_the_most_visited_answer_searches_the_whole_deadline,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(test_a_root_outside_the_bound_plans_without_the_shortcuts,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(test_a_system_of_one_group_plans_the_optimum, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_local_search_three_groups, setup, teardown),
      cmocka_unit_test_setup_teardown(test_local_search_summed_risk_with_penalty, setup, teardown),
      cmocka_unit_test_setup_teardown(test_histories_deeper_than_a_key_keep_exact_states, setup,
                                      teardown),
      cmocka_unit_test(test_an_arena_holds_no_more_than_its_memory),
      cmocka_unit_test(test_rollout_policy_names_round_trip),
      cmocka_unit_test_setup_teardown(test_balanced_rollouts_without_a_candidate_fall_back, setup,
                                      teardown),
  };
  const char *only = getenv("RECONF_TEST_FILTER"); /* e.g. "*oracle*", for debugging */
  if (only != NULL) {
    cmocka_set_test_filter(only);
  }
  return cmocka_run_group_tests(tests, NULL, NULL);
}
