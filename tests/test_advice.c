/* Mission advice (reconf/advice.h): on the reference three steps from the
 * end after the standard configuration (a mission often lost), the advice
 * reaches the threshold when a reduction exists, keeps its bounds (distance,
 * floor, appended steps), gives nothing when the plan already meets the
 * threshold, is the same for the same seed, reports a success that an
 * independent replay of its plan on its mission gives, and cannot be made
 * smaller by a speed step. */
#include "unit.h"

#include "planner_fixture.h"

#define START 13 /* three steps left, the last two with real risk */

typedef struct {
  rc_parallel_t *par;
  rc_advisor_t *adv;
  rc_plan_t plan;
  rc_advice_request_t req;
} advice_case_t;

/* The planner's plan from START, and an advisor with `cfg`. */
static void prepare(fixture_t *f, const rc_advice_config_t *cfg, advice_case_t *c) {
  advance_standard(f, START);
  rc_planner_config_t pc;
  rc_planner_config_default(&pc, PARTICLES);
  pc.iterations = 300;
  rc_status_t st = RC_E_STATE;
  c->par = rc_parallel_create(&pc, 1, &f->scenario.system, RC_INTEGRATOR_CVODE, 4, f->arena,
                              f->arena_size, &st);
  assert_int_equal(st, RC_OK);
  const int previous = rc_system_standard(&f->scenario.system);
  rc_rng_t rng;
  rc_rng_seed(&rng, 5);
  assert_int_equal(rc_parallel_plan(c->par, &f->root, &f->mission, START, previous, &rng, &c->plan),
                   RC_OK);
  c->adv = rc_advisor_create(cfg, &f->scenario.system, &f->scenario.vessel, PARTICLES, &st);
  assert_int_equal(st, RC_OK);
  assert_non_null(c->adv);
  c->req = (rc_advice_request_t){.root = &f->root, .mission = &f->mission, .step = START,
                                 .previous = previous, .plan = &c->plan, .seed = 9};
}

static void release(advice_case_t *c) {
  rc_advisor_destroy(c->adv);
  rc_parallel_destroy(c->par);
}

static void config(rc_advice_config_t *cfg, double min_success, double max_loss_m) {
  rc_advice_config_default(cfg);
  cfg->min_success = min_success;
  cfg->max_loss_m = max_loss_m;
}

/* The advised speeds never rise, stay above the floor, and the distance
 * taken off is what the profile says. */
static void assert_profile_consistent(const fixture_t *f, const rc_advice_config_t *cfg,
                                      const rc_advice_t *a) {
  double lowered = 0.0;
  for (size_t t = 0; t < f->mission.steps; t++) {
    assert_true(a->speed_mps[t] <= f->mission.speed_mps[t] + 1e-12);
    if (t < START) {
      assert_true(a->speed_mps[t] == f->mission.speed_mps[t]);
    } else if (a->speed_mps[t] < f->mission.speed_mps[t]) {
      assert_true(a->speed_mps[t] >= cfg->min_speed_mps - 1e-12);
    }
    lowered += (f->mission.speed_mps[t] - a->speed_mps[t]) * cfg->step_s;
  }
  assert_close(a->lowered_m, lowered, 1e-9, 1e-6);
  assert_true(a->lowered_m <= cfg->max_loss_m + 1e-6);
}

static void advice_reaches_the_threshold_when_a_reduction_exists(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  config(&cfg, 0.0, 1e6);
  advice_case_t c;
  prepare(f, &cfg, &c);
  assert_true(c.plan.predicted_success < 0.95); /* the case is one that needs advice */
  rc_advisor_destroy(c.adv);
  cfg.min_success = 0.95;
  c.adv = rc_advisor_create(&cfg, &f->scenario.system, &f->scenario.vessel, PARTICLES, NULL);
  rc_advice_t a;
  assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &a), RC_OK);
  assert_true(a.sought);
  assert_true(a.reached);
  assert_true(a.success >= 0.95);
  assert_true(a.success > a.success_before);
  assert_true(a.lowered_m > 0.0);
  assert_true(a.changed_steps >= 1 && a.changed_steps <= 3);
  assert_int_equal(a.added_steps, 0);
  assert_close(a.given_up_m, a.lowered_m, 0.0, 0.0);
  assert_int_equal(a.steps, f->mission.steps);
  assert_int_equal(a.plan.steps, f->mission.steps - START);
  assert_true(a.replays > 0);
  assert_profile_consistent(f, &cfg, &a);
  release(&c);
}

static void advice_respects_the_distance_bound_and_the_floor(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  config(&cfg, 0.999, 3.0 * RC_ADVICE_DEFAULT_SPEED_STEP_MPS * RC_ADVICE_DEFAULT_STEP_S);
  cfg.min_speed_mps = 6.0; /* only the last step (6.1 m/s) may go down, by 0.1 */
  advice_case_t c;
  prepare(f, &cfg, &c);
  rc_advice_t a;
  assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &a), RC_OK);
  assert_true(a.sought);
  assert_profile_consistent(f, &cfg, &a);
  for (size_t t = START; t + 1 < f->mission.steps; t++) {
    assert_true(a.speed_mps[t] == f->mission.speed_mps[t]); /* below the floor already */
  }
  assert_true(a.lowered_m <= 0.1 * cfg.step_s + 1e-6);
  assert_int_equal(a.reached, a.success >= cfg.min_success);
  release(&c);
}

static void a_delay_sails_the_distance_in_appended_steps(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  config(&cfg, 0.95, 1e6);
  cfg.max_added_steps = 2;
  advice_case_t c;
  prepare(f, &cfg, &c);
  rc_advice_t a;
  assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &a), RC_OK);
  assert_true(a.sought);
  assert_true(a.added_steps >= 1 && a.added_steps <= 2);
  assert_int_equal(a.steps, f->mission.steps + a.added_steps);
  assert_int_equal(a.plan.steps, a.steps - START);
  assert_close(a.given_up_m, 0.0, 0.0, 0.0);
  double before = 0.0, after = 0.0;
  for (size_t t = START; t < a.steps; t++) {
    before += t < f->mission.steps ? f->mission.speed_mps[t] : 0.0;
    after += a.speed_mps[t];
    /* appended steps no faster than the lightest remaining step (4.2 m/s) */
    assert_true(t < f->mission.steps || a.speed_mps[t] <= 4.2 + 1e-12);
  }
  assert_close(after, before, 1e-12, 1e-9); /* the whole distance is still sailed */
  assert_true(a.lowered_m > 0.0);
  release(&c);
}

static void nothing_is_sought_when_the_plan_meets_the_threshold(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  config(&cfg, 0.0, 1e6);
  advice_case_t c;
  prepare(f, &cfg, &c);
  rc_advice_t a;
  assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &a), RC_OK); /* off */
  assert_false(a.sought);
  rc_advisor_destroy(c.adv);
  cfg.min_success = c.plan.predicted_success; /* met exactly */
  c.adv = rc_advisor_create(&cfg, &f->scenario.system, &f->scenario.vessel, PARTICLES, NULL);
  assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &a), RC_OK);
  assert_false(a.sought);
  assert_int_equal(a.replays, 0);
  assert_close(a.lowered_m, 0.0, 0.0, 0.0);
  release(&c);
}

static void the_same_seed_gives_the_same_advice(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  config(&cfg, 0.97, 1e6);
  advice_case_t c;
  prepare(f, &cfg, &c);
  rc_advice_t a, b;
  assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &a), RC_OK);
  assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &b), RC_OK);
  assert_true(a.sought && b.sought);
  assert_int_equal(a.steps, b.steps);
  assert_memory_equal(a.speed_mps, b.speed_mps, a.steps * sizeof(double));
  assert_memory_equal(a.plan.plan, b.plan.plan, a.plan.steps * sizeof(int));
  assert_true(a.success == b.success);
  assert_int_equal(a.replays, b.replays);
  release(&c);
}

static void the_advised_success_is_an_independent_replay(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  config(&cfg, 0.95, 1e6);
  advice_case_t c;
  prepare(f, &cfg, &c);
  rc_advice_t a;
  assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &a), RC_OK);
  assert_true(a.reached);
  rc_mission_t advised;
  assert_int_equal(rc_advice_mission(c.adv, &a, &advised), RC_OK);
  assert_int_equal(advised.steps, a.steps);
  f->mission = advised; /* replay_loss plays the fixture's mission */
  const double loss = replay_loss(f, a.plan.plan, START, -1, 1, 0.0);
  assert_close(a.success, 1.0 - loss, 0.0, 1e-12);
  assert_close(a.plan.predicted_success, a.success, 0.0, 0.0);
  double summed = 0.0;
  for (size_t k = 0; k < a.plan.steps; k++) {
    summed += a.plan.predicted_risk[k];
  }
  assert_close(a.plan.predicted_summed_risk, summed, 1e-12, 0.0);
  assert_close(summed, replay_loss(f, a.plan.plan, START, -1, 0, 0.0), 0.0, 1e-12);
  release(&c);
}

/* Least at the speed step: raising any lowered step by 0.1 m/s under the
 * advised plan loses the threshold (the undo pass stopped for a reason). */
static void no_lowered_step_can_be_raised_by_a_speed_step(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  config(&cfg, 0.95, 1e6);
  advice_case_t c;
  prepare(f, &cfg, &c);
  rc_advice_t a;
  assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &a), RC_OK);
  assert_true(a.reached && a.changed_steps >= 1);
  const rc_mission_t original = f->mission;
  unsigned checked = 0;
  for (size_t t = START; t < original.steps; t++) {
    if (a.speed_mps[t] < original.speed_mps[t]) {
      double speed[RC_MAX_STEPS];
      memcpy(speed, a.speed_mps, sizeof speed);
      speed[t] += cfg.speed_step_mps;
      assert_int_equal(rc_mission_build(&f->mission, &f->scenario.vessel, &f->scenario.system,
                                        speed, a.steps),
                       RC_OK);
      assert_true(1.0 - replay_loss(f, a.plan.plan, START, -1, 1, 0.0) < cfg.min_success);
      checked++;
    }
  }
  assert_int_equal(checked, a.changed_steps);
  f->mission = original;
  release(&c);
}

static void bad_settings_and_requests_are_rejected(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  const char *why = NULL;
  config(&cfg, 1.5, 0.0);
  assert_int_equal(rc_advice_config_check(&cfg, &why), RC_E_INVALID_ARG);
  assert_non_null(why);
  config(&cfg, 0.9, -1.0);
  assert_int_equal(rc_advice_config_check(&cfg, &why), RC_E_INVALID_ARG);
  config(&cfg, 0.9, NAN);
  assert_int_equal(rc_advice_config_check(&cfg, &why), RC_E_INVALID_ARG);
  config(&cfg, 0.9, 0.0);
  cfg.speed_step_mps = 0.0;
  assert_int_equal(rc_advice_config_check(&cfg, &why), RC_E_INVALID_ARG);
  config(&cfg, 0.9, 0.0);
  cfg.max_added_steps = RC_MAX_STEPS + 1;
  assert_int_equal(rc_advice_config_check(&cfg, &why), RC_E_INVALID_ARG);
  config(&cfg, 0.9, 0.0);
  cfg.max_moves = 0;
  assert_int_equal(rc_advice_config_check(&cfg, &why), RC_E_INVALID_ARG);
  rc_status_t st = RC_OK;
  assert_null(rc_advisor_create(&cfg, &f->scenario.system, &f->scenario.vessel, PARTICLES, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  config(&cfg, 0.9, 1e6);
  assert_int_equal(rc_advice_config_check(&cfg, &why), RC_OK);
  assert_null(why);
  advice_case_t c;
  prepare(f, &cfg, &c);
  rc_advice_t a;
  rc_advice_request_t bad = c.req;
  bad.step = f->mission.steps;
  assert_int_equal(rc_advice_seek(c.adv, c.par, &bad, &a), RC_E_INVALID_ARG);
  bad = c.req;
  bad.given_up_m = -1.0;
  assert_int_equal(rc_advice_seek(c.adv, c.par, &bad, &a), RC_E_INVALID_ARG);
  assert_int_equal(rc_advice_seek(c.adv, NULL, &c.req, &a), RC_E_INVALID_ARG);
  assert_int_equal(rc_advice_mission(c.adv, &(rc_advice_t){.sought = 0}, &f->mission),
                   RC_E_INVALID_ARG);
  release(&c);
}

/* On a system whose switch budget is spent (max_switches 1, one switch in
 * the history) after E1/M1, a configuration one would leave, the advised
 * plan keeps to the history: every step stays in E1/M1. The control: the
 * same request without the history does switch. */
static void the_advised_plan_keeps_to_the_constraints_history(void **state) {
  fixture_t *f = *state;
  f->scenario.system.max_switches = 1;
  fixture_prepare(f);
  rc_advice_config_t cfg;
  config(&cfg, 0.999, 1e6);
  advice_case_t c;
  prepare(f, &cfg, &c);
  rc_constraints_t k;
  rc_constraints_from_system(&k, &f->scenario.system);
  assert_true(k.active);
  const int stay = 0; /* E1/M1 */
  rc_history_t h;
  rc_history_start(&h, stay);
  h.switches = 1;
  rc_rng_t rng;
  for (int with_history = 1; with_history >= 0; with_history--) {
    rc_rng_seed(&rng, 5);
    if (with_history) {
      assert_int_equal(rc_parallel_set_history(c.par, &h), RC_OK);
    }
    assert_int_equal(rc_parallel_plan(c.par, &f->root, &f->mission, START, stay, &rng, &c.plan),
                     RC_OK);
    c.req.previous = stay;
    c.req.history = with_history ? &h : NULL;
    rc_advice_t a;
    assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &a), RC_OK);
    assert_true(a.sought);
    int switched = 0;
    for (size_t d = 0; d < a.plan.steps; d++) {
      switched |= a.plan.plan[d] != stay;
    }
    assert_int_equal(switched, !with_history);
  }
  release(&c);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(advice_reaches_the_threshold_when_a_reduction_exists, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(advice_respects_the_distance_bound_and_the_floor, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(a_delay_sails_the_distance_in_appended_steps, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(nothing_is_sought_when_the_plan_meets_the_threshold, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(the_same_seed_gives_the_same_advice, setup, teardown),
      cmocka_unit_test_setup_teardown(the_advised_success_is_an_independent_replay, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(no_lowered_step_can_be_raised_by_a_speed_step, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(bad_settings_and_requests_are_rejected, setup, teardown),
      cmocka_unit_test_setup_teardown(the_advised_plan_keeps_to_the_constraints_history, setup,
                                      teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
