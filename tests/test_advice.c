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

/* Every setting's each end is refused with its reason, and so is each
 * missing or inconsistent part of an advisor or a request. */
static void every_setting_and_request_part_is_checked(void **state) {
  fixture_t *f = *state;
  const struct {
    int field;
    double value;
    const char *needle;
  } bad[] = {
      {0, -0.1, "min success"},      {0, NAN, "min success"},
      {1, 2e12, "max distance loss"}, {2, -1.0, "added-step speed"},
      {2, 51.0, "added-step speed"},  {3, 51.0, "speed step"},
      {4, -1.0, "minimum speed"},     {4, 51.0, "minimum speed"},
      {5, 0.0, "step duration"},      {5, 2e7, "step duration"},
      {6, RC_ADVICE_MAX_MOVES + 1, "max moves"},
  };
  for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
    rc_advice_config_t cfg;
    config(&cfg, 0.9, 1e6);
    const double x = bad[b].value;
    switch (bad[b].field) {
    case 0: cfg.min_success = x; break;
    case 1: cfg.max_loss_m = x; break;
    case 2: cfg.added_speed_mps = x; break;
    case 3: cfg.speed_step_mps = x; break;
    case 4: cfg.min_speed_mps = x; break;
    case 5: cfg.step_s = x; break;
    default: cfg.max_moves = (unsigned)x; break;
    }
    const char *why = NULL;
    assert_int_equal(rc_advice_config_check(&cfg, &why), RC_E_INVALID_ARG);
    if (why == NULL || strstr(why, bad[b].needle) == NULL) {
      fail_msg("case %zu: '%s' does not say '%s'", b, why ? why : "(none)", bad[b].needle);
    }
    assert_int_equal(rc_advice_config_check(&cfg, NULL), RC_E_INVALID_ARG);
  }
  const char *why = NULL;
  assert_int_equal(rc_advice_config_check(NULL, &why), RC_E_INVALID_ARG);
  assert_string_equal(why, "no configuration");
  rc_advice_config_t cfg;
  config(&cfg, 0.9, 1e6);
  const rc_system_t *sys = &f->scenario.system;
  const rc_vessel_params_t *v = &f->scenario.vessel;
  assert_null(rc_advisor_create(&cfg, NULL, v, PARTICLES, NULL));
  assert_null(rc_advisor_create(&cfg, sys, NULL, PARTICLES, NULL));
  assert_null(rc_advisor_create(&cfg, sys, v, 0, NULL));
  assert_null(rc_advisor_create(&cfg, sys, v, RC_MAX_PARTICLES + 1, NULL));
  assert_null(rc_advisor_config(NULL));
  assert_true(rc_advice_distance_m(NULL, 0, 1.0) == 0.0);
  advice_case_t c;
  prepare(f, &cfg, &c);
  assert_int_equal(rc_advisor_set_max_loss(NULL, 1.0), RC_E_INVALID_ARG);
  assert_int_equal(rc_advisor_set_max_loss(c.adv, -1.0), RC_E_INVALID_ARG);
  assert_int_equal(rc_advisor_set_max_loss(c.adv, NAN), RC_E_INVALID_ARG);
  assert_int_equal(rc_advisor_set_max_loss(c.adv, 2e12), RC_E_INVALID_ARG);
  assert_true(rc_advisor_config(c.adv)->max_loss_m == 1e6); /* the refusals changed nothing */
  assert_int_equal(rc_advisor_set_max_loss(c.adv, 5.0), RC_OK);
  assert_true(rc_advisor_config(c.adv)->max_loss_m == 5.0);
  rc_advice_t a;
  rc_plan_t short_plan = c.plan;
  short_plan.steps--;
  for (int part = 0; part < 9; part++) {
    rc_advice_request_t r = c.req;
    rc_advisor_t *adv = c.adv;
    rc_advice_request_t *req = &r;
    rc_advice_t *out = &a;
    switch (part) {
    case 0: r.root = NULL; break;
    case 1: r.mission = NULL; break;
    case 2: r.plan = NULL; break;
    case 3: r.plan = &short_plan; break; /* not the plan from the request's step */
    case 4: r.given_up_m = NAN; break;
    case 5: adv = NULL; break;
    case 6: req = NULL; break;
    case 7: out = NULL; break;
    default: f->root.count--; break; /* an estimate of another size */
    }
    assert_int_equal(rc_advice_seek(adv, c.par, req, out), RC_E_INVALID_ARG);
  }
  f->root.count++;
  const rc_advice_t sought = {.sought = 1, .steps = f->mission.steps};
  rc_mission_t m;
  assert_int_equal(rc_advice_mission(NULL, &sought, &m), RC_E_INVALID_ARG);
  assert_int_equal(rc_advice_mission(c.adv, NULL, &m), RC_E_INVALID_ARG);
  assert_int_equal(rc_advice_mission(c.adv, &sought, NULL), RC_E_INVALID_ARG);
  release(&c);
}

/* A planner that never answers in time: one thread whose deadline passes
 * at the first read of its tick clock (RC_E_DEADLINE before any answer, as
 * a daemon's planner on a loaded machine). In its own arena of *mem. */
typedef struct {
  unit_tick_clock_t ticks;
  rc_clock_t clock;
  void *mem;
  rc_parallel_t *par;
} late_planner_t;

static void late_planner_open(late_planner_t *l, const fixture_t *f) {
  l->clock = unit_tick_clock(&l->ticks, 1e-3);
  rc_planner_config_t pc;
  rc_planner_config_default(&pc, PARTICLES);
  pc.iterations = 0;
  pc.deadline_ms = 0.5;
  pc.clock = &l->clock;
  const size_t bytes = 8u << 20;
  l->mem = malloc(bytes);
  assert_non_null(l->mem);
  rc_status_t st = RC_E_STATE;
  l->par = rc_parallel_create(&pc, 1, &f->scenario.system, RC_INTEGRATOR_CVODE, 4, l->mem, bytes,
                              &st);
  assert_int_equal(st, RC_OK);
}

static void late_planner_close(late_planner_t *l) {
  rc_parallel_destroy(l->par);
  free(l->mem);
}

/* When the advised mission gets no plan in time, the advice is the
 * incumbent plan under the advised speeds (not an error): its
 * configurations, its success raised by the moves alone. And a search of
 * one move makes exactly one. */
static void without_a_plan_in_time_the_incumbent_is_advised(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  config(&cfg, 0.95, 1e6);
  advice_case_t c;
  prepare(f, &cfg, &c);
  late_planner_t late;
  late_planner_open(&late, f);
  rc_advice_t a;
  assert_int_equal(rc_advice_seek(c.adv, late.par, &c.req, &a), RC_OK);
  assert_true(a.sought);
  assert_int_equal(a.plan.steps, c.plan.steps);
  assert_memory_equal(a.plan.plan, c.plan.plan, c.plan.steps * sizeof c.plan.plan[0]);
  assert_true(a.success > a.success_before);
  assert_int_equal(a.reached, a.success >= cfg.min_success);
  rc_advisor_destroy(c.adv);
  cfg.min_success = 0.999; /* out of reach of one move */
  cfg.max_moves = 1;
  c.adv = rc_advisor_create(&cfg, &f->scenario.system, &f->scenario.vessel, PARTICLES, NULL);
  assert_int_equal(rc_advice_seek(c.adv, late.par, &c.req, &a), RC_OK);
  assert_int_equal(a.moves, 1);
  assert_int_equal(a.changed_steps, 1);
  assert_false(a.reached);
  late_planner_close(&late);
  release(&c);
}

/* A stopped planner (its cancel flag set, as reconfd's on a signal) is
 * the same for the advice as a late one: the incumbent stays. And a
 * distance bound of one speed step's distance allows one move of one
 * speed step, however far from the threshold. */
static void a_stopped_planner_and_the_distance_bound_leave_one_move(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  config(&cfg, 0.999, RC_ADVICE_DEFAULT_SPEED_STEP_MPS * RC_ADVICE_DEFAULT_STEP_S);
  advice_case_t c;
  prepare(f, &cfg, &c);
  atomic_int stop;
  atomic_init(&stop, 1);
  rc_planner_config_t pc;
  rc_planner_config_default(&pc, PARTICLES);
  pc.cancel = &stop;
  const size_t bytes = 8u << 20;
  void *mem = malloc(bytes);
  rc_status_t st = RC_E_STATE;
  rc_parallel_t *stopped =
      rc_parallel_create(&pc, 1, &f->scenario.system, RC_INTEGRATOR_CVODE, 4, mem, bytes, &st);
  assert_int_equal(st, RC_OK);
  rc_advice_t a;
  assert_int_equal(rc_advice_seek(c.adv, stopped, &c.req, &a), RC_OK);
  assert_int_equal(a.moves, 1);
  assert_close(a.lowered_m, cfg.max_loss_m, 1e-12, 0.0);
  assert_memory_equal(a.plan.plan, c.plan.plan, c.plan.steps * sizeof c.plan.plan[0]);
  assert_false(a.reached);
  rc_parallel_destroy(stopped);
  free(mem);
  release(&c);
}

/* Appended steps at a set speed, half a speed step: a move of one speed
 * step needs exactly two of them, larger moves more. With one allowed no
 * move fits, and nothing is advised; with two, one move of one speed step,
 * sailed again in two steps at that speed. */
static void appended_steps_at_a_set_speed_bound_the_moves(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  config(&cfg, 0.999, 1e6);
  cfg.added_speed_mps = cfg.speed_step_mps / 2.0;
  cfg.max_added_steps = 1;
  advice_case_t c;
  prepare(f, &cfg, &c);
  late_planner_t late; /* the plans of the advised missions are not what is checked */
  late_planner_open(&late, f);
  rc_advice_t a;
  assert_int_equal(rc_advice_seek(c.adv, late.par, &c.req, &a), RC_OK);
  assert_true(a.sought);
  assert_int_equal(a.moves, 0);
  assert_int_equal(a.added_steps, 0);
  assert_true(a.lowered_m == 0.0);
  rc_advisor_destroy(c.adv);
  cfg.max_added_steps = 2;
  c.adv = rc_advisor_create(&cfg, &f->scenario.system, &f->scenario.vessel, PARTICLES, NULL);
  assert_int_equal(rc_advice_seek(c.adv, late.par, &c.req, &a), RC_OK);
  assert_int_equal(a.moves, 1);
  assert_int_equal(a.added_steps, 2);
  assert_close(a.lowered_m, cfg.speed_step_mps * cfg.step_s, 1e-12, 0.0);
  for (size_t t = f->mission.steps; t < a.steps; t++) {
    assert_close(a.speed_mps[t], cfg.added_speed_mps, 1e-12, 0.0);
  }
  late_planner_close(&late);
  release(&c);
}

/* Advice on demand missions (cfg.form RC_MISSION_DEMANDS): every "speed"
 * setting is a demand, 0 to 1e9, so a step of 100 is one and 2e9 is not; a
 * form that is neither is refused; a request on a mission of the other
 * form is refused; the advised mission is the demand mission of the
 * advised values. */
static void demand_advice_takes_demands_and_missions_of_its_form(void **state) {
  fixture_t *f = *state;
  rc_advice_config_t cfg;
  const char *why = NULL;
  config(&cfg, 0.9, 1e6);
  cfg.speed_step_mps = 100.0;
  assert_int_equal(rc_advice_config_check(&cfg, &why), RC_E_INVALID_ARG);
  assert_non_null(strstr(why, "speed step must be in (0, 50] m/s"));
  cfg.form = RC_MISSION_DEMANDS;
  cfg.added_speed_mps = 5e8;
  cfg.min_speed_mps = 1e3;
  why = NULL;
  assert_int_equal(rc_advice_config_check(&cfg, &why), RC_OK);
  assert_null(why);
  const struct {
    int field;
    double value;
    const char *needle;
  } bad[] = {
      {0, 2e9, "demand step must be in (0, 1e9]"}, {0, 0.0, "demand step"},
      {1, 2e9, "added-step demand must be 0..1e9"}, {1, -1.0, "added-step demand"},
      {2, 2e9, "minimum demand must be 0..1e9"},    {2, NAN, "minimum demand"},
  };
  for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
    rc_advice_config_t c = cfg;
    switch (bad[b].field) {
    case 0: c.speed_step_mps = bad[b].value; break;
    case 1: c.added_speed_mps = bad[b].value; break;
    default: c.min_speed_mps = bad[b].value; break;
    }
    why = NULL;
    assert_int_equal(rc_advice_config_check(&c, &why), RC_E_INVALID_ARG);
    if (why == NULL || strstr(why, bad[b].needle) == NULL) {
      fail_msg("case %zu: '%s' does not say '%s'", b, why ? why : "(none)", bad[b].needle);
    }
  }
  for (int form = -1; form <= 2; form += 3) {
    rc_advice_config_t c = cfg;
    c.form = (rc_mission_form_t)form;
    assert_int_equal(rc_advice_config_check(&c, &why), RC_E_INVALID_ARG);
    assert_non_null(strstr(why, "speeds or demands"));
    rc_status_t st = RC_OK;
    assert_null(rc_advisor_create(&c, &f->scenario.system, &f->scenario.vessel, PARTICLES, &st));
    assert_int_equal(st, RC_E_INVALID_ARG);
  }
  /* An advisor of demand missions, asked about the fixture's speed mission. */
  cfg.speed_step_mps = 0.5;
  cfg.added_speed_mps = 0.0;
  cfg.min_speed_mps = 0.0;
  advice_case_t c;
  prepare(f, &cfg, &c);
  rc_advice_t a;
  assert_int_equal(f->mission.form, RC_MISSION_SPEEDS);
  assert_int_equal(rc_advice_seek(c.adv, c.par, &c.req, &a), RC_E_INVALID_ARG);
  /* the same values as demands: a mission of the advisor's form is taken */
  rc_mission_t demands;
  assert_int_equal(rc_mission_build_demands(&demands, &f->scenario.system, f->mission.speed_mps,
                                            f->mission.steps),
                   RC_OK);
  rc_advice_request_t req = c.req;
  req.mission = &demands;
  assert_int_equal(rc_advice_seek(c.adv, c.par, &req, &a), RC_OK);
  /* the advised mission is a demand mission of the advised values */
  rc_advice_t sought = {.sought = 1, .steps = 3};
  sought.speed_mps[0] = 75.0, sought.speed_mps[1] = 400.0, sought.speed_mps[2] = 0.0;
  rc_mission_t got, expected;
  assert_int_equal(rc_advice_mission(c.adv, &sought, &got), RC_OK);
  assert_int_equal(rc_mission_build_demands(&expected, &f->scenario.system, sought.speed_mps, 3),
                   RC_OK);
  assert_memory_equal(&got, &expected, sizeof got);
  assert_int_equal(got.form, RC_MISSION_DEMANDS);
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
      cmocka_unit_test_setup_teardown(every_setting_and_request_part_is_checked, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(without_a_plan_in_time_the_incumbent_is_advised, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(appended_steps_at_a_set_speed_bound_the_moves, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(a_stopped_planner_and_the_distance_bound_leave_one_move,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(demand_advice_takes_demands_and_missions_of_its_form, setup,
                                      teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
