/* The root's alternatives (rc_planner_root_alternatives, explain.h): one per
 * allowed configuration, visits that add up to the search's iterations, the
 * chosen one's continuation equal to the plan's replay and, with exact
 * returns, no alternative whose continuation beats it; the bookkeeping
 * keeps exact sequences over estimated ones. */
#include "unit.h"

#include <math.h>

#include "explain.h"
#include "planner_fixture.h"

#define START 8 /* a step whose alternatives differ (risk on the last steps) */

/* A planner for cfg in the fixture's arena; rollouts on a workspace of
 * their own (*roll, for the caller to destroy) when they use fewer
 * particles. */
static rc_planner_t *explaining_planner(fixture_t *f, rc_planner_config_t *cfg,
                                        rc_powerchain_t **roll) {
  *roll = NULL;
  rc_model_t roll_model = f->model;
  if (cfg->rollout_particles < cfg->particles) {
    *roll = rc_powerchain_create(&f->scenario.system, cfg->rollout_particles);
    assert_non_null(*roll);
    roll_model = rc_powerchain_model(*roll);
  }
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(cfg, &f->model, &roll_model, f->arena, f->arena_size, &st);
  assert_int_equal(st, RC_OK);
  assert_non_null(p);
  return p;
}

static void plan_from_start(fixture_t *f, rc_planner_t *p, rc_plan_t *plan) {
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, START,
                                   rc_system_standard(&f->scenario.system), &rng, plan),
                   RC_OK);
}

/* Checks every explanation must pass; returns the chosen alternative. */
static rc_alternative_t check_alternatives(fixture_t *f, const rc_plan_t *plan,
                                           const rc_alternative_t *alt, size_t count) {
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t n_allowed = f->model.ops->allowed(f->model.self, START, allowed);
  assert_int_equal(count, n_allowed);
  uint64_t visits = 0;
  size_t chosen = count;
  for (size_t k = 0; k < count; k++) {
    assert_int_equal(alt[k].configuration, allowed[k]);
    assert_true(alt[k].visits >= 1); /* the root's children come first */
    assert_true(isfinite(alt[k].value) && alt[k].value <= 0.0);
    assert_true(isfinite(alt[k].continuation_risk) && alt[k].continuation_risk >= 0.0);
    assert_true(alt[k].continuation_success >= 0.0 && alt[k].continuation_success <= 1.0);
    assert_true(isfinite(alt[k].continuation_loss) && alt[k].continuation_loss >= 0.0);
    visits += alt[k].visits;
    if (alt[k].chosen) {
      assert_int_equal(chosen, count); /* only one */
      chosen = k;
    }
  }
  assert_int_equal(visits, plan->stats.iterations);
  assert_true(chosen < count);
  assert_int_equal(alt[chosen].configuration, plan->chosen);
  const double replayed = replay_loss(f, plan->plan, START, -1, 0, 0.0);
  assert_true(fabs(alt[chosen].continuation_risk - replayed) < 1e-9);
  assert_true(alt[chosen].continuation_risk == plan->predicted_summed_risk);
  assert_true(alt[chosen].continuation_success == plan->predicted_success);
  assert_true(alt[chosen].continuation_loss == plan->predicted_loss);
  return alt[chosen];
}

static void test_exact_alternatives_explain_the_choice(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.rollout_particles = PARTICLES; /* every return exact */
  cfg.iterations = 400;
  cfg.explain = 1;
  rc_powerchain_t *roll;
  rc_planner_t *p = explaining_planner(f, &cfg, &roll);
  rc_plan_t plan;
  plan_from_start(f, p, &plan);
  rc_alternative_t alt[RC_MAX_CONFIGURATIONS];
  const size_t count = rc_planner_root_alternatives(p, alt, RC_MAX_CONFIGURATIONS);
  const rc_alternative_t chosen = check_alternatives(f, &plan, alt, count);
  int differ = 0;
  for (size_t k = 0; k < count; k++) {
    assert_int_equal(alt[k].continuation_exact, 1);
    /* the plan is the best exact sequence under the objective (the default,
     * success-then-steps): no alternative's loss is less */
    assert_true(alt[k].continuation_loss >= chosen.continuation_loss - 1e-12);
    differ |= alt[k].continuation_loss > chosen.continuation_loss + 1e-6;
  }
  assert_true(differ); /* the step is a real choice */
}

static void test_subsampled_alternatives_are_complete(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES); /* 20 rollout particles of 40 */
  cfg.iterations = 300;
  cfg.explain = 1;
  rc_powerchain_t *roll;
  rc_planner_t *p = explaining_planner(f, &cfg, &roll);
  rc_plan_t plan;
  plan_from_start(f, p, &plan);
  rc_alternative_t alt[RC_MAX_CONFIGURATIONS];
  const size_t count = rc_planner_root_alternatives(p, alt, RC_MAX_CONFIGURATIONS);
  check_alternatives(f, &plan, alt, count);
  rc_powerchain_destroy(roll);
}

static void test_cap_and_off_write_nothing_more(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 100;
  cfg.rollout_particles = PARTICLES;
  rc_powerchain_t *roll;
  rc_planner_t *p = explaining_planner(f, &cfg, &roll); /* explain off */
  rc_plan_t plan;
  assert_int_equal(rc_planner_root_alternatives(p, NULL, 0), 0);
  plan_from_start(f, p, &plan);
  rc_alternative_t alt[3];
  assert_int_equal(rc_planner_root_alternatives(p, alt, 3), 0);
  assert_int_equal(rc_planner_root_alternatives(NULL, alt, 3), 0);

  cfg.explain = 1;
  p = explaining_planner(f, &cfg, &roll);
  assert_int_equal(rc_planner_root_alternatives(p, alt, 3), 0); /* no plan yet */
  plan_from_start(f, p, &plan);
  memset(alt, 0xab, sizeof alt);
  const size_t count = rc_planner_root_alternatives(p, alt, 2);
  assert_true(count > 2);
  assert_true(alt[1].visits >= 1);
  unsigned char untouched[sizeof alt[2]];
  memset(untouched, 0xab, sizeof untouched);
  assert_memory_equal(&alt[2], untouched, sizeof untouched);
  assert_int_equal(rc_planner_root_alternatives(p, NULL, 0), count);
  assert_int_equal(rc_planner_root_alternatives(p, NULL, 1), 0); /* no room given */
}

static void test_parallel_gives_the_answering_search(void **state) {
  fixture_t *f = *state;
  advance_standard(f, START);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 200;
  cfg.explain = 1;
  rc_status_t st;
  rc_parallel_t *par = rc_parallel_create(&cfg, 2, &f->scenario.system, RC_INTEGRATOR_CVODE, 4,
                                          f->arena, f->arena_size, &st);
  assert_non_null(par);
  assert_int_equal(rc_parallel_root_alternatives(par, NULL, 0), 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  rc_plan_t plan;
  assert_int_equal(rc_parallel_plan(par, &f->root, &f->mission, START,
                                    rc_system_standard(&f->scenario.system), &rng, &plan),
                   RC_OK);
  rc_alternative_t alt[RC_MAX_CONFIGURATIONS];
  const size_t count = rc_parallel_root_alternatives(par, alt, RC_MAX_CONFIGURATIONS);
  assert_true(count >= 2);
  uint64_t visits = 0;
  for (size_t k = 0; k < count; k++) {
    visits += alt[k].visits;
    if (alt[k].chosen) {
      assert_int_equal(alt[k].configuration, plan.chosen);
      assert_true(alt[k].continuation_risk == plan.predicted_summed_risk);
    }
  }
  assert_int_equal(visits, cfg.iterations / 2); /* one search's share */
  rc_parallel_destroy(par);
}

/* explain.h: exact beats estimated whatever the returns; then the higher. */
static void test_exact_sequences_replace_estimates(void **state) {
  (void)state;
  unsigned char mem[1 << 16] __attribute__((aligned(64)));
  rc_arena_t arena;
  rc_arena_init(&arena, mem, sizeof mem);
  assert_true(rc_explain_bytes(3) <= sizeof mem);
  rc_explain_t *ex = rc_explain_create(3, &arena);
  assert_non_null(ex);
  rc_explain_reset(ex, 2);
  assert_null(rc_explain_sequence(ex, 1));
  const uint16_t a[2] = {1, 0}, b[2] = {1, 2}, c[2] = {1, 1};
  rc_explain_record(ex, a, -0.1, 0);
  assert_int_equal(rc_explain_sequence(ex, 1)[1], 0);
  rc_explain_record(ex, b, -0.5, 1); /* worse, but exact */
  assert_int_equal(rc_explain_sequence(ex, 1)[1], 2);
  assert_int_equal(rc_explain_exact(ex, 1), 1);
  rc_explain_record(ex, a, -0.01, 0); /* estimates no longer count */
  assert_int_equal(rc_explain_sequence(ex, 1)[1], 2);
  rc_explain_record(ex, c, -0.2, 1);
  assert_int_equal(rc_explain_sequence(ex, 1)[1], 1);
  assert_null(rc_explain_sequence(ex, 0));
  rc_explain_reset(ex, 2);
  assert_null(rc_explain_sequence(ex, 1));
}

/* explain.h: carved from arenas of every size up to rc_explain_bytes, the
 * table is NULL until all of it fits (the bookkeeping, then each of its
 * arrays), usable once it does, and always fits at rc_explain_bytes. */
static void test_the_table_is_carved_whole_or_not_at_all(void **state) {
  (void)state;
  unsigned char mem[1 << 16] __attribute__((aligned(64)));
  const size_t need = rc_explain_bytes(3);
  assert_true(need <= sizeof mem);
  size_t refused = 0, first_fit = 0;
  for (size_t size = 0; size <= need; size += 8) {
    rc_arena_t arena;
    rc_arena_init(&arena, mem, size);
    rc_explain_t *ex = rc_explain_create(3, &arena);
    if (ex == NULL) {
      assert_int_equal(first_fit, 0); /* a larger arena never fails where a smaller fit */
      refused++;
      continue;
    }
    first_fit = first_fit ? first_fit : size;
    rc_explain_reset(ex, 2);
    const uint16_t seq[2] = {2, 1};
    rc_explain_record(ex, seq, -0.5, 1);
    assert_int_equal(rc_explain_sequence(ex, 2)[1], 1);
    assert_int_equal(rc_explain_exact(ex, 2), 1);
  }
  /* refused from the empty arena past the room for the bookkeeping alone */
  assert_true(refused * 8 > 64);
  assert_true(first_fit > 0 && first_fit <= need);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_exact_alternatives_explain_the_choice, setup, teardown),
      cmocka_unit_test_setup_teardown(test_subsampled_alternatives_are_complete, setup, teardown),
      cmocka_unit_test_setup_teardown(test_cap_and_off_write_nothing_more, setup, teardown),
      cmocka_unit_test_setup_teardown(test_parallel_gives_the_answering_search, setup, teardown),
      cmocka_unit_test(test_exact_sequences_replace_estimates),
      cmocka_unit_test(test_the_table_is_carved_whole_or_not_at_all),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
