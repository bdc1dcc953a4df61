/* Root-parallel planner (reconf/parallel.h): one thread is exactly the
 * single planner; several are reproducible for a seed and a thread count,
 * find the exhaustive optimum on a short mission, split the budget and the
 * arena, keep the deadline (on an injected clock, and on the real one
 * with its documented fallback), and reject bad settings. */
#include "unit.h"

#include "planner_fixture.h"

#define START 13 /* three steps left, the last two with real risk */

static void config(rc_planner_config_t *cfg, uint64_t iterations) {
  rc_planner_config_default(cfg, PARTICLES);
  cfg->iterations = iterations;
  /* The root-parallel tree search is what is checked: three steps are few
   * enough sequences for the exact solution, which would answer alone. */
  cfg->exact_sequences = 0;
  cfg->stall_iterations = 0; /* and it runs its whole budget */
}

static rc_parallel_t *make_parallel(fixture_t *f, const rc_planner_config_t *cfg,
                                    unsigned threads) {
  rc_status_t st = RC_E_STATE;
  rc_parallel_t *par = rc_parallel_create(cfg, threads, &f->scenario.system,
                                          RC_INTEGRATOR_CVODE, 4, f->arena, f->arena_size, &st);
  assert_int_equal(st, RC_OK);
  assert_non_null(par);
  assert_int_equal(rc_parallel_threads(par), threads);
  return par;
}

static rc_status_t plan_with(rc_parallel_t *par, fixture_t *f, uint64_t seed, rc_plan_t *plan) {
  rc_rng_t rng;
  rc_rng_seed(&rng, seed);
  return rc_parallel_plan(par, &f->root, &f->mission, START, rc_system_standard(&f->scenario.system), &rng,
                          plan);
}

/* Best summed risk over all 9^3 sequences of the last three steps. */
static double exhaustive_optimum(fixture_t *f) {
  const rc_system_t *sys = &f->scenario.system;
  const size_t bytes = rc_particles_bytes(sys, PARTICLES);
  void *mem[3];
  rc_particles_t set[3];
  for (int d = 0; d < 3; d++) {
    mem[d] = malloc(bytes);
    assert_int_equal(rc_particles_init(&set[d], sys, PARTICLES, mem[d], bytes), RC_OK);
  }
  const rc_demand_t *demand = &f->mission.demand[START];
  const size_t n = sys->configurations;
  double best = 1e300;
  for (size_t ca = 0; ca < n; ca++) {
    assert_int_equal(rc_powerchain_transition(f->prop, &f->root, &set[0], ca, &demand[0]), RC_OK);
    const double ra = rc_powerchain_risk(sys, &set[0], ca, &demand[0]);
    for (size_t cb = 0; cb < n; cb++) {
      assert_int_equal(rc_powerchain_transition(f->prop, &set[0], &set[1], cb, &demand[1]), RC_OK);
      const double rb = rc_powerchain_risk(sys, &set[1], cb, &demand[1]);
      for (size_t cc = 0; cc < n; cc++) {
        assert_int_equal(rc_powerchain_transition(f->prop, &set[1], &set[2], cc, &demand[2]),
                         RC_OK);
        const double total = ra + rb + rc_powerchain_risk(sys, &set[2], cc, &demand[2]);
        best = total < best ? total : best;
      }
    }
  }
  for (int d = 0; d < 3; d++) {
    free(mem[d]);
  }
  return best;
}

static void one_thread_is_exactly_the_single_planner(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  config(&cfg, 600);
  static rc_plan_t single, parallel;
  rc_status_t st;
  void *mem = malloc(f->arena_size);
  assert_non_null(mem);
  rc_powerchain_t *roll = rc_powerchain_create(&f->scenario.system, cfg.rollout_particles);
  assert_non_null(roll);
  const rc_model_t roll_model = rc_powerchain_model(roll);
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, &roll_model, mem, f->arena_size, &st);
  assert_non_null(p);
  rc_rng_t rng;
  rc_rng_seed(&rng, 3);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, START, rc_system_standard(&f->scenario.system),
                                   &rng, &single),
                   RC_OK);
  rc_parallel_t *par = make_parallel(f, &cfg, 1);
  assert_int_equal(plan_with(par, f, 3, &parallel), RC_OK);
  assert_same_plan(&single, &parallel);
  rc_parallel_destroy(par);
  rc_powerchain_destroy(roll);
  free(mem);
}

static void two_threads_give_the_same_plan_for_the_same_seed(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  config(&cfg, 1000);
  static rc_plan_t a, b;
  rc_parallel_t *par = make_parallel(f, &cfg, 2);
  assert_int_equal(plan_with(par, f, 8, &a), RC_OK);
  assert_int_equal(plan_with(par, f, 8, &b), RC_OK); /* the same workers, a second job */
  assert_same_plan(&a, &b);
  rc_parallel_destroy(par);
  par = make_parallel(f, &cfg, 2); /* and a fresh planner */
  assert_int_equal(plan_with(par, f, 8, &b), RC_OK);
  assert_same_plan(&a, &b);
  rc_parallel_destroy(par);
}

/* The threads share the budget, and the statistics add up over them. */
static void threads_split_the_iterations_and_the_arena(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  config(&cfg, 1001);
  static rc_plan_t plan;
  for (unsigned threads = 2; threads <= 3; threads++) {
    rc_parallel_t *par = make_parallel(f, &cfg, threads);
    assert_int_equal(plan_with(par, f, 4, &plan), RC_OK);
    assert_int_equal(plan.stats.iterations, 1001);
    assert_true(plan.stats.arena_size <= f->arena_size);
    assert_true(plan.stats.arena_size > f->arena_size - 64 * threads);
    assert_true(plan.stats.nodes >= threads * (1 + f->scenario.system.configurations));
    rc_parallel_destroy(par);
  }
}

static void two_threads_find_the_exhaustive_optimum(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  const double optimum = exhaustive_optimum(f);
  assert_true(optimum > 0.0);
  rc_planner_config_t cfg;
  config(&cfg, 1500);
  static rc_plan_t plan;
  rc_parallel_t *par = make_parallel(f, &cfg, 2);
  assert_int_equal(plan_with(par, f, 5, &plan), RC_OK);
  assert_int_equal(plan.steps, 3);
  assert_true(fabs(plan.predicted_summed_risk - optimum) < 1e-9);
  rc_parallel_destroy(par);
}

/* The deadline on an injected clock of 0.1 ms a read, which both threads
 * share: the same reads on any machine. Each search stops at its first read
 * past the deadline, so the plan's time is the deadline and a few reads. */
static void deadline_is_respected_with_two_threads(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  unit_tick_clock_t ticks;
  const rc_clock_t clock = unit_tick_clock(&ticks, 1e-4);
  rc_planner_config_t cfg;
  config(&cfg, 0);
  cfg.deadline_ms = 20.0;
  cfg.clock = &clock;
  /* The tree search alone: it has the whole deadline (200 reads between
   * the threads) and gets past the root's children in it. */
  cfg.greedy_seed = 0;
  cfg.improve = RC_IMPROVE_NONE;
  static rc_plan_t plan;
  rc_parallel_t *par = make_parallel(f, &cfg, 2);
  assert_int_equal(plan_with(par, f, 6, &plan), RC_OK);
  assert_true(plan.stats.deadline_hit);
  assert_true(plan.stats.seconds >= 0.020);
  assert_true(plan.stats.seconds < 0.021);
  assert_true(plan.stats.iterations > 9);
  rc_parallel_destroy(par);
  /* With the first plan and the local search, the deadline holds too. */
  config(&cfg, 0);
  cfg.deadline_ms = 20.0;
  cfg.clock = &clock;
  par = make_parallel(f, &cfg, 2);
  assert_int_equal(plan_with(par, f, 6, &plan), RC_OK);
  assert_true(plan.stats.seconds < 0.021);
  assert_true(plan.chosen >= 0);
  rc_parallel_destroy(par);
}

/* A deadline that passes before any search has an answer (the first read
 * is past it): the documented RC_E_DEADLINE, which the caller turns into
 * the system's fallback. */
static void deadline_before_any_answer_is_reported(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  unit_tick_clock_t ticks;
  const rc_clock_t clock = unit_tick_clock(&ticks, 1e-3);
  rc_planner_config_t cfg;
  config(&cfg, 0);
  cfg.deadline_ms = 0.5;
  cfg.clock = &clock;
  static rc_plan_t plan;
  rc_parallel_t *par = make_parallel(f, &cfg, 2);
  assert_int_equal(plan_with(par, f, 6, &plan), RC_E_DEADLINE);
  assert_int_equal(rc_parallel_root_alternatives(par, NULL, 0), 0);
  rc_parallel_destroy(par);
}

/* On the real clock (the threads as they run, for ThreadSanitizer): a
 * 20 ms deadline gives an answer, or, on a machine too slow to finish the
 * first plan in 20 ms, the documented RC_E_DEADLINE (the local search may
 * answer before the deadline when nothing is left to improve). The upper
 * bound is a safety net, not a budget. */
static void deadline_on_the_real_clock_answers_or_falls_back(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  config(&cfg, 0);
  cfg.deadline_ms = 20.0;
  static rc_plan_t plan;
  rc_parallel_t *par = make_parallel(f, &cfg, 2);
  const rc_status_t st = plan_with(par, f, 6, &plan);
  assert_true(st == RC_OK || st == RC_E_DEADLINE);
  if (st == RC_OK) {
    assert_true(plan.stats.deadline_hit);
    assert_true(plan.stats.seconds < 300.0);
    assert_true(plan.chosen >= 0);
  }
  rc_parallel_destroy(par);
}

static void bad_settings_are_rejected(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  config(&cfg, 100);
  rc_status_t st = RC_OK;
  const rc_system_t *params = &f->scenario.system;
  assert_null(rc_parallel_create(&cfg, 0, params, RC_INTEGRATOR_CVODE, 4, f->arena,
                                 f->arena_size, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  assert_null(rc_parallel_create(&cfg, RC_MAX_THREADS + 1, params, RC_INTEGRATOR_CVODE, 4,
                                 f->arena, f->arena_size, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  /* Each thread's share must hold a planner. */
  const size_t need = rc_planner_min_bytes(&cfg, &f->model);
  assert_null(rc_parallel_create(&cfg, 2, params, RC_INTEGRATOR_CVODE, 4, f->arena,
                                 2 * need - 1, &st));
  assert_int_equal(st, RC_E_NO_MEMORY);
  cfg.iterations = 0; /* no budget at all */
  assert_null(rc_parallel_create(&cfg, 2, params, RC_INTEGRATOR_CVODE, 4, f->arena,
                                 f->arena_size, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  rc_parallel_destroy(NULL);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  assert_int_equal(rc_parallel_plan(NULL, &f->root, &f->mission, START,
                                    rc_system_standard(&f->scenario.system), &rng, &plan),
                   RC_E_INVALID_ARG);
}

/* Each missing argument is refused, and a planner that has not answered
 * has no alternatives to give. */
/* A factory that counts what it makes and frees, and fails on request. */
typedef struct {
  const rc_system_t *sys;
  int opened, closed, released;
  int fail_at; /* the open call that fails (1-based); 0: none */
} counting_factory_t;

static int counting_open(void *ctx, size_t particles, int rollout, rc_model_t *out) {
  counting_factory_t *c = ctx;
  (void)rollout;
  if (++c->opened == c->fail_at) {
    return 0;
  }
  rc_powerchain_t *pc = rc_powerchain_create(c->sys, particles);
  assert_non_null(pc);
  *out = rc_powerchain_model(pc);
  return 1;
}

static void counting_close(void *ctx, rc_model_t *model) {
  ((counting_factory_t *)ctx)->closed++;
  rc_powerchain_destroy(model->self);
}

static void counting_release(void *ctx) { ((counting_factory_t *)ctx)->released++; }

/* The planner takes its models from the caller's factory: one per thread
 * (and one more per thread for rollouts of another particle count), all
 * closed and the factory released at destroy; a failed open is
 * RC_E_NO_MEMORY, closes what was made and leaves the factory to the caller. */
static void models_come_from_the_callers_factory(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  config(&cfg, 200);
  cfg.rollout_particles = PARTICLES / 2;
  counting_factory_t c = {.sys = &f->scenario.system};
  const rc_model_factory_t factory = {
      .open = counting_open, .close = counting_close, .release = counting_release, .ctx = &c};
  rc_status_t st = RC_E_STATE;
  rc_parallel_t *par = rc_parallel_create_with(&cfg, 2, &factory, f->arena, f->arena_size, &st);
  assert_int_equal(st, RC_OK);
  assert_int_equal(c.opened, 4); /* tree and rollouts, two threads */
  static rc_plan_t plan;
  assert_int_equal(plan_with(par, f, 1, &plan), RC_OK);
  assert_true(plan.chosen >= 0);
  rc_parallel_destroy(par);
  assert_int_equal(c.closed, 4);
  assert_int_equal(c.released, 1);
  c = (counting_factory_t){.sys = &f->scenario.system, .fail_at = 3};
  assert_null(rc_parallel_create_with(&cfg, 2, &factory, f->arena, f->arena_size, &st));
  assert_int_equal(st, RC_E_NO_MEMORY);
  assert_int_equal(c.closed, 2); /* what it made before the failure */
  assert_int_equal(c.released, 0);
  rc_model_factory_t half = factory;
  half.close = NULL;
  assert_null(rc_parallel_create_with(&cfg, 2, &half, f->arena, f->arena_size, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
}

static void every_missing_argument_is_refused_and_nothing_is_answered(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  config(&cfg, 50);
  cfg.explain = 1; /* the alternatives are kept */
  const rc_system_t *sys = &f->scenario.system;
  assert_null(rc_parallel_create(NULL, 1, sys, RC_INTEGRATOR_CVODE, 4, f->arena, f->arena_size,
                                 NULL));
  assert_null(rc_parallel_create(&cfg, 1, NULL, RC_INTEGRATOR_CVODE, 4, f->arena, f->arena_size,
                                 NULL));
  assert_null(rc_parallel_create(&cfg, 1, sys, RC_INTEGRATOR_CVODE, 4, NULL, f->arena_size,
                                 NULL));
  rc_parallel_t *par = make_parallel(f, &cfg, 2);
  rc_alternative_t alt[RC_MAX_CONFIGURATIONS];
  assert_int_equal(rc_parallel_root_alternatives(par, alt, RC_MAX_CONFIGURATIONS), 0);
  assert_int_equal(rc_parallel_root_alternatives(NULL, alt, RC_MAX_CONFIGURATIONS), 0);
  assert_int_equal(rc_parallel_set_history(NULL, NULL), RC_E_INVALID_ARG);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  const int standard = rc_system_standard(sys);
  assert_int_equal(rc_parallel_plan(par, NULL, &f->mission, START, standard, &rng, &plan),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_parallel_plan(par, &f->root, NULL, START, standard, &rng, &plan),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_parallel_plan(par, &f->root, &f->mission, START, standard, NULL, &plan),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_parallel_plan(par, &f->root, &f->mission, START, standard, &rng, NULL),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_parallel_root_alternatives(par, alt, RC_MAX_CONFIGURATIONS), 0);
  rc_history_t start; /* every search takes it (ignored here: no constraints) */
  rc_history_start(&start, standard);
  assert_int_equal(rc_parallel_set_history(par, NULL), RC_E_INVALID_ARG); /* the first search's */
  assert_int_equal(rc_parallel_set_history(par, &start), RC_OK);
  assert_int_equal(plan_with(par, f, 1, &plan), RC_OK);
  assert_true(rc_parallel_root_alternatives(par, alt, RC_MAX_CONFIGURATIONS) > 0);
  rc_parallel_destroy(par);
}

/* With more threads than iterations every search still runs the budget of
 * one: two threads' answer counts twice what one thread's search of that
 * budget runs. */
static void more_threads_than_iterations_each_still_answer(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  config(&cfg, 1);
  static rc_plan_t one, two;
  rc_parallel_t *par = make_parallel(f, &cfg, 1);
  assert_int_equal(plan_with(par, f, 3, &one), RC_OK);
  rc_parallel_destroy(par);
  par = make_parallel(f, &cfg, 2);
  assert_int_equal(plan_with(par, f, 3, &two), RC_OK);
  assert_true(one.stats.iterations >= 1);
  assert_int_equal(two.stats.iterations, 2 * one.stats.iterations);
  assert_int_equal(two.steps, f->mission.steps - START);
  rc_parallel_destroy(par);
}

/* Rollouts on their own workspace (fewer particles, the RK4 integrator)
 * are as reproducible as the tree's: the same seed gives the same plan on
 * two planners made alike, with one thread and with two. */
static void rollouts_on_their_own_workspace_are_reproducible(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  config(&cfg, 100);
  cfg.rollout_particles = PARTICLES / 2;
  const size_t half = f->arena_size / 2;
  unsigned char *arena = f->arena;
  for (unsigned threads = 1; threads <= 2; threads++) {
    static rc_plan_t a, b;
    rc_status_t st = RC_E_STATE;
    rc_parallel_t *p = rc_parallel_create(&cfg, threads, &f->scenario.system, RC_INTEGRATOR_RK4,
                                          4, arena, half, &st);
    assert_int_equal(st, RC_OK);
    rc_parallel_t *q = rc_parallel_create(&cfg, threads, &f->scenario.system, RC_INTEGRATOR_RK4,
                                          4, arena + half, half, &st);
    assert_int_equal(st, RC_OK);
    assert_int_equal(plan_with(p, f, 7, &a), RC_OK);
    assert_int_equal(plan_with(q, f, 7, &b), RC_OK);
    assert_int_equal(a.chosen, b.chosen);
    assert_memory_equal(a.plan, b.plan, a.steps * sizeof a.plan[0]);
    assert_memory_equal(a.predicted_risk, b.predicted_risk, a.steps * sizeof a.predicted_risk[0]);
    rc_parallel_destroy(p);
    rc_parallel_destroy(q);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(one_thread_is_exactly_the_single_planner, setup, teardown),
      cmocka_unit_test_setup_teardown(two_threads_give_the_same_plan_for_the_same_seed, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(threads_split_the_iterations_and_the_arena, setup, teardown),
      cmocka_unit_test_setup_teardown(two_threads_find_the_exhaustive_optimum, setup, teardown),
      cmocka_unit_test_setup_teardown(deadline_is_respected_with_two_threads, setup, teardown),
      cmocka_unit_test_setup_teardown(deadline_before_any_answer_is_reported, setup, teardown),
      cmocka_unit_test_setup_teardown(deadline_on_the_real_clock_answers_or_falls_back, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(bad_settings_are_rejected, setup, teardown),
      cmocka_unit_test_setup_teardown(models_come_from_the_callers_factory, setup, teardown),
      cmocka_unit_test_setup_teardown(every_missing_argument_is_refused_and_nothing_is_answered,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(more_threads_than_iterations_each_still_answer, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(rollouts_on_their_own_workspace_are_reproducible, setup,
                                      teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
