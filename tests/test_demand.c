/* Uncertain demand (reconf/demand.h, the speed standard deviations of
 * reconf/mission.h and the drawn transitions of reconf/powerchain.h): the
 * draws are a reproducible function of (key, particle, step), a known step
 * is today's demand exactly, each particle is scored and degraded with its
 * own demand, and the planner's exact returns equal an independent replay,
 * with one search thread or two. */
#include "unit.h"

#include "planner_fixture.h"

#define SAMPLES 20000

static void normal_draws_are_a_function_of_key_particle_and_step(void **state) {
  (void)state;
  assert_true(rc_demand_normal(7, 3, 5) == rc_demand_normal(7, 3, 5));
  assert_true(rc_demand_normal(7, 3, 5) != rc_demand_normal(8, 3, 5));
  assert_true(rc_demand_normal(7, 3, 5) != rc_demand_normal(7, 4, 5));
  assert_true(rc_demand_normal(7, 3, 5) != rc_demand_normal(7, 3, 6));
  /* standard normal: mean 0 and variance 1 within 4 standard errors */
  double sum = 0.0, sum2 = 0.0, lag = 0.0;
  double previous = 0.0;
  for (size_t i = 0; i < SAMPLES; i++) {
    const double z = rc_demand_normal(42, i / 8, i % 8);
    assert_true(z >= -RC_DEMAND_Z_MAX && z <= RC_DEMAND_Z_MAX);
    sum += z;
    sum2 += z * z;
    lag += z * previous;
    previous = z;
  }
  const double mean = sum / SAMPLES, var = sum2 / SAMPLES - mean * mean;
  assert_close(mean, 0.0, 0.0, 4.0 / sqrt(SAMPLES));
  assert_close(var, 1.0, 0.0, 4.0 * sqrt(2.0 / SAMPLES));
  assert_close(lag / SAMPLES, 0.0, 0.0, 4.0 / sqrt(SAMPLES)); /* neighbours uncorrelated */
}

static rc_mission_t reference_mission(void) {
  rc_scenario_t s;
  rc_scenario_default(&s);
  rc_mission_t m;
  assert_int_equal(rc_scenario_mission(&s, &m), RC_OK);
  return m;
}

static void a_known_step_draws_the_mission_demand_exactly(void **state) {
  (void)state;
  rc_mission_t m = reference_mission();
  assert_false(rc_mission_uncertain(&m, 0));
  for (size_t t = 0; t < m.steps; t++) {
    const rc_demand_t d = rc_demand_draw(&m, 17, t);
    assert_memory_equal(&d, &m.demand[t], sizeof d);
    assert_memory_equal(&m.demand_max[t], &m.demand[t], sizeof d);
    assert_true(rc_demand_speed(&m, 17, t) == m.speed_mps[t]);
  }
  rc_rng_t a, b;
  rc_rng_seed(&a, 5);
  rc_rng_seed(&b, 5);
  double u;
  const rc_demand_t d = rc_demand_sample(&m, 3, 0, &a, &u);
  assert_memory_equal(&d, &m.demand[3], sizeof d);
  assert_true(u == m.speed_mps[3]);
  assert_true(rc_rng_next(&a) == rc_rng_next(&b)); /* the stream was not touched */
}

static void the_cubic_power_law_is_the_vessel_model(void **state) {
  (void)state;
  rc_mission_t m = reference_mission();
  rc_vessel_params_t v;
  rc_vessel_params_default(&v);
  rc_system_t sys;
  rc_system_reference(&sys);
  const double speeds[] = {0.5, 3.0, 4.4, 6.1, 9.0};
  for (size_t k = 0; k < sizeof speeds / sizeof speeds[0]; k++) {
    rc_vessel_operating_point_t op;
    assert_int_equal(rc_vessel_operating_point(&v, speeds[k], &op), RC_OK);
    const rc_demand_t want = rc_chain_demand(&sys, op.power_kw);
    const rc_demand_t got = rc_mission_demand_at(&m, speeds[k]);
    assert_close(got.stage[0], want.stage[0], 1e-12, 0.0);
    assert_close(got.stage[1], want.stage[1], 1e-12, 0.0);
  }
}

static void speed_sd_is_validated_and_drawn_speeds_are_clamped(void **state) {
  (void)state;
  rc_mission_t m = reference_mission();
  const rc_mission_t before = m;
  double sd[RC_MAX_STEPS] = {0.0};
  sd[2] = -0.1;
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_E_INVALID_ARG);
  sd[2] = NAN;
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_E_INVALID_ARG);
  sd[2] = RC_MAX_SPEED_MPS * 2.0;
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps + 1), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_set_speed_sd(NULL, sd, 1), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_set_speed_sd(&m, NULL, 1), RC_E_INVALID_ARG);
  /* a mission rc_mission_build did not make (no chain): no demand to bound */
  rc_mission_t unbuilt = m;
  unbuilt.stages = 0;
  assert_int_equal(rc_mission_set_speed_sd(&unbuilt, sd, 1), RC_E_INVALID_ARG);
  assert_memory_equal(&m, &before, sizeof m);
  sd[2] = 40.0; /* huge: many draws below 0 and above the largest speed */
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_OK);
  assert_true(rc_mission_uncertain(&m, 2));
  assert_false(rc_mission_uncertain(&m, 3));
  int low = 0, high = 0;
  for (size_t i = 0; i < 1000; i++) {
    const double u = rc_demand_speed(&m, i, 2);
    assert_true(u >= 0.0 && u <= RC_MAX_SPEED_MPS);
    low += u == 0.0;
    high += u == RC_MAX_SPEED_MPS;
  }
  assert_true(low > 100 && high > 100);
  assert_close(m.demand_bound[2].stage[0],
               rc_mission_demand_at(&m, RC_MAX_SPEED_MPS).stage[0], 1e-15, 0.0);
}

static void keyed_draws_bound_every_particle_and_reach_the_bound(void **state) {
  (void)state;
  rc_mission_t m = reference_mission();
  double sd[RC_MAX_STEPS];
  for (size_t t = 0; t < m.steps; t++) {
    sd[t] = t == 4 ? 0.0 : 0.1 * m.speed_mps[t];
  }
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_OK);
  rc_mission_draw(&m, 99, 50);
  assert_true(rc_mission_demand_max(&m, 50, 0) == &m.demand_max[0]);
  assert_true(rc_mission_demand_max(&m, 51, 0) == &m.demand_bound[0]);
  for (size_t t = 0; t < m.steps; t++) {
    double most = 0.0;
    for (size_t i = 0; i < 50; i++) {
      const rc_demand_t d = rc_demand_draw(&m, i, t);
      assert_true(d.stage[1] <= m.demand_max[t].stage[1]);
      most = fmax(most, d.stage[1]);
    }
    assert_true(most == m.demand_max[t].stage[1]);
    assert_true(m.demand_max[t].stage[1] <= m.demand_bound[t].stage[1]);
  }
}

/* --- The power chain with drawn demands --- */

typedef struct {
  rc_system_t sys;
  rc_powerchain_t *pc;
  void *mem;
  rc_particles_t set;
} chain_t;

static void chain_open(chain_t *c, size_t n, uint64_t seed) {
  rc_system_reference(&c->sys);
  c->pc = rc_powerchain_create(&c->sys, n);
  assert_non_null(c->pc);
  const size_t bytes = rc_particles_bytes(&c->sys, n);
  c->mem = malloc(bytes);
  assert_int_equal(rc_particles_init(&c->set, &c->sys, n, c->mem, bytes), RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, seed);
  assert_int_equal(rc_particles_sample_prior(&c->set, n, &c->sys, &rng), RC_OK);
}

static void chain_close(chain_t *c) {
  rc_powerchain_destroy(c->pc);
  free(c->mem);
}

static void sd_zero_drawn_transitions_are_todays_exactly(void **state) {
  (void)state;
  chain_t a, b;
  chain_open(&a, 30, 3);
  chain_open(&b, 30, 3);
  rc_mission_t m = reference_mission();
  rc_mission_draw(&m, 1234, 30); /* a key changes nothing at known steps */
  const size_t c = (size_t)rc_system_standard(&a.sys);
  for (size_t t = 0; t < m.steps; t++) {
    assert_int_equal(rc_powerchain_transition(a.pc, &a.set, &a.set, c, &m.demand[t]), RC_OK);
    assert_int_equal(rc_powerchain_transition_drawn(b.pc, &b.set, &b.set, c, &m, t), RC_OK);
    for (size_t d = 0; d < a.sys.state_dim; d++) {
      assert_memory_equal(a.set.state[d], b.set.state[d], 30 * sizeof(double));
    }
    assert_true(rc_powerchain_risk(&a.sys, &a.set, c, &m.demand[t]) ==
                rc_powerchain_risk_drawn(&b.sys, &b.set, c, &m, t));
  }
  assert_int_equal(rc_powerchain_transition_drawn(b.pc, &b.set, &b.set, c, &m, m.steps),
                   RC_E_INVALID_ARG);
  chain_close(&a);
  chain_close(&b);
}

/* The configuration running E1 alone with both motors. */
static size_t e1_alone(const rc_system_t *sys) {
  for (size_t c = 0; c < sys->configurations; c++) {
    if (sys->configuration[c].subset[0] == 1u && sys->configuration[c].subset[1] == 3u) {
      return c;
    }
  }
  fail_msg("no E1/M1+M2 configuration");
  return 0;
}

static void each_particle_falls_short_against_its_own_demand(void **state) {
  (void)state;
  chain_t ch;
  chain_open(&ch, 200, 4);
  const size_t c = e1_alone(&ch.sys);
  /* a mean speed at the edge of what E1 and the motors carry when new:
   * about half the draws exceed it */
  rc_mission_t m = reference_mission();
  const double cap_kw = rc_engine_max_power_kw(&BOOST(ch.sys.unit[0]).engine, 0.0);
  const double motors_new_kw =
      ECC(ch.sys.unit[2]).motor.rated_power_kw + ECC(ch.sys.unit[3]).motor.rated_power_kw;
  const double p_kw = fmin((cap_kw - m.stage_load[1]) * m.stage_efficiency[1], motors_new_kw);
  m.speed_mps[0] = cbrt(p_kw / m.value_coeff) * (1.0 - 1e-9);
  m.demand[0] = rc_mission_demand_at(&m, m.speed_mps[0]);
  double sd[1] = {0.3};
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, 1), RC_OK);
  rc_mission_draw(&m, 77, 200);
  for (size_t d = 0; d < ch.sys.state_dim; d++) { /* every particle new */
    memset(ch.set.state[d], 0, 200 * sizeof(double));
  }
  size_t shorts = 0;
  double weight = 0.0;
  for (size_t i = 0; i < 200; i++) {
    const rc_demand_t own = rc_demand_draw(&m, i, 0);
    const int s = rc_powerchain_is_short_drawn(&ch.sys, &ch.set, i, c, &m, 0);
    const double motors_kw = rc_powerchain_group_capacity(&ch.sys, &ch.set, i, 1, 3u);
    assert_int_equal(s, own.stage[1] > cap_kw || own.stage[0] > motors_kw);
    assert_int_equal(s, rc_powerchain_is_short(&ch.sys, &ch.set, i, c, &own));
    shorts += (size_t)s;
    weight += s ? ch.set.weight[i] : 0.0;
  }
  assert_true(shorts > 60 && shorts < 140);
  assert_close(rc_powerchain_risk_drawn(&ch.sys, &ch.set, c, &m, 0), weight, 1e-12, 0.0);
  /* the mean demand would have no particle short */
  assert_true(rc_powerchain_risk(&ch.sys, &ch.set, c, &m.demand[0]) == 0.0);
  chain_close(&ch);
}

/* Check that the model's mark_short of every group under configuration c
 * at step t flags exactly the particles rc_powerchain_is_short_drawn does;
 * returns how many it flags. */
static size_t assert_marks_as_drawn(const rc_model_t *model, const rc_system_t *sys,
                                  const rc_particles_t *set, size_t c, const rc_mission_t *m,
                                  size_t t) {
  unsigned char flags[80] = {0};
  assert_true(set->count <= sizeof flags);
  model->ops->mark_short(model->self, set, c, m, t, (1u << sys->groups) - 1u, flags);
  size_t flagged = 0;
  for (size_t i = 0; i < set->count; i++) {
    assert_int_equal(flags[i] != 0, rc_powerchain_is_short_drawn(sys, set, i, c, m, t));
    flagged += flags[i] != 0;
  }
  return flagged;
}

/* The chain draws each uncertain step's demands once per key: stepping its
 * groups and scoring the step reuse them, a step already drawn is not drawn
 * again, and a changed key (another standard deviation or sea states with
 * the same seed, another seed) draws anew, with the demands the new key
 * gives. */
static void a_steps_draws_are_made_once_per_key(void **state) {
  (void)state;
  enum { N = 40 };
  chain_t ch, big;
  chain_open(&ch, N, 6);
  chain_open(&big, 2 * N, 7);
  rc_mission_t m = reference_mission();
  double sd[RC_MAX_STEPS];
  for (size_t t = 0; t < m.steps; t++) {
    sd[t] = t == 5 ? 0.0 : 0.1 * m.speed_mps[t];
  }
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_OK);
  rc_mission_draw(&m, 99, N);
  const rc_model_t model = rc_powerchain_model(ch.pc);
  const size_t all = (size_t)rc_system_standard(&ch.sys), one = e1_alone(&ch.sys);
  assert_true(rc_powerchain_draws(ch.pc) == 0);
  for (size_t g = 0; g < ch.sys.groups; g++) {
    assert_int_equal(model.ops->step_group(model.self, &ch.set, g, one, &m, 3), RC_OK);
  }
  assert_marks_as_drawn(&model, &ch.sys, &ch.set, all, &m, 3);
  const size_t flagged = assert_marks_as_drawn(&model, &ch.sys, &ch.set, one, &m, 3);
  assert_true(flagged > 0 && flagged < N); /* the draws decide: some short, some not */
  assert_true(rc_powerchain_draws(ch.pc) == N); /* two group steps, two scorings: one draw */
  assert_int_equal(model.ops->step_group(model.self, &ch.set, 0, all, &m, 4), RC_OK);
  assert_int_equal(model.ops->step_group(model.self, &ch.set, 0, all, &m, 5), RC_OK);
  assert_marks_as_drawn(&model, &ch.sys, &ch.set, one, &m, 3);
  assert_true(rc_powerchain_draws(ch.pc) == 2 * N); /* step 4's; step 5 is known */
  sd[3] *= 2.0; /* the same seed, another distribution at step 3 */
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_OK);
  rc_mission_draw(&m, 99, N);
  assert_marks_as_drawn(&model, &ch.sys, &ch.set, one, &m, 3);
  assert_true(rc_powerchain_draws(ch.pc) == 3 * N);
  rc_mission_draw(&m, 100, N);
  assert_marks_as_drawn(&model, &ch.sys, &ch.set, one, &m, 3);
  assert_true(rc_powerchain_draws(ch.pc) == 4 * N);
  const double weights[2] = {1.0, 1.0}, factors[2] = {1.0, 1.1}; /* the same seed again */
  assert_int_equal(rc_mission_set_sea_states(&m, weights, factors, 2), RC_OK);
  rc_mission_draw(&m, 100, N);
  assert_marks_as_drawn(&model, &ch.sys, &ch.set, one, &m, 3);
  assert_true(rc_powerchain_draws(ch.pc) == 5 * N);
  /* a set larger than the workspace's is scored by drawing as it goes */
  assert_marks_as_drawn(&model, &ch.sys, &big.set, one, &m, 3);
  assert_true(rc_powerchain_draws(ch.pc) == 5 * N);
  chain_close(&ch);
  chain_close(&big);
}

static void each_particle_degrades_under_its_own_demand(void **state) {
  (void)state;
  chain_t all, one;
  chain_open(&all, 12, 5);
  chain_open(&one, 1, 5);
  /* RK4 is element-wise: one particle alone gives exactly its entry of the vector */
  assert_int_equal(rc_powerchain_set_integrator(all.pc, RC_INTEGRATOR_RK4, 8), RC_OK);
  assert_int_equal(rc_powerchain_set_integrator(one.pc, RC_INTEGRATOR_RK4, 8), RC_OK);
  rc_mission_t m = reference_mission();
  double sd[RC_MAX_STEPS];
  for (size_t t = 0; t < m.steps; t++) {
    sd[t] = 0.15 * m.speed_mps[t];
  }
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_OK);
  rc_mission_draw(&m, 2024, 12);
  const size_t c = (size_t)rc_system_standard(&all.sys);
  double before[RC_MAX_STATE_DIM][12];
  for (size_t d = 0; d < all.sys.state_dim; d++) {
    memcpy(before[d], all.set.state[d], sizeof before[d]);
  }
  assert_int_equal(rc_powerchain_transition_drawn(all.pc, &all.set, &all.set, c, &m, 1), RC_OK);
  int differs = 0;
  for (size_t i = 0; i < 12; i++) {
    for (size_t d = 0; d < all.sys.state_dim; d++) {
      one.set.state[d][0] = before[d][i];
    }
    for (size_t d = 0; d < all.sys.param_dim; d++) {
      one.set.param[d][0] = all.set.param[d][i];
    }
    const rc_demand_t own = rc_demand_draw(&m, i, 1);
    assert_int_equal(rc_powerchain_transition(one.pc, &one.set, &one.set, c, &own), RC_OK);
    for (size_t d = 0; d < all.sys.state_dim; d++) {
      assert_true(one.set.state[d][0] == all.set.state[d][i]);
    }
    /* and not what the mean demand gives */
    for (size_t d = 0; d < all.sys.state_dim; d++) {
      one.set.state[d][0] = before[d][i];
    }
    assert_int_equal(rc_powerchain_transition(one.pc, &one.set, &one.set, c, &m.demand[1]),
                     RC_OK);
    differs += one.set.state[0][0] != all.set.state[0][i];
  }
  assert_true(differs >= 10);
  chain_close(&all);
  chain_close(&one);
}

/* --- The planner --- */

/* The summed risk of `plan` from step `start`, replayed with the drawn
 * transitions and shortfalls. */
static double replay_drawn(fixture_t *f, const int *plan, size_t start) {
  const rc_system_t *sys = &f->scenario.system;
  const size_t bytes = rc_particles_bytes(sys, PARTICLES);
  void *mem = malloc(bytes);
  rc_particles_t set;
  assert_int_equal(rc_particles_init(&set, sys, PARTICLES, mem, bytes), RC_OK);
  assert_int_equal(rc_particles_copy(&set, &f->root), RC_OK);
  double loss = 0.0;
  for (size_t t = start; t < f->mission.steps; t++) {
    const size_t a = (size_t)plan[t - start];
    assert_int_equal(rc_powerchain_transition_drawn(f->prop, &set, &set, a, &f->mission, t),
                     RC_OK);
    loss += rc_powerchain_risk_drawn(sys, &set, a, &f->mission, t);
  }
  free(mem);
  return loss;
}

static void uncertain_fixture(fixture_t *f, double fraction) {
  f->scenario.speed_sd_fraction = fraction;
  fixture_prepare(f);
  assert_true(rc_mission_uncertain(&f->mission, 0));
  rc_mission_draw(&f->mission, 31337, PARTICLES);
  advance_standard(f, 6);
}

static void planner_exact_returns_equal_an_independent_replay(void **state) {
  fixture_t *f = *state;
  uncertain_fixture(f, 0.1);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 300;
  cfg.rollout_particles = PARTICLES; /* rollouts on the tree's workspace */
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, &f->model, f->arena, f->arena_size, &st);
  assert_non_null(p);
  static rc_plan_t plan, again;
  rc_rng_t rng;
  rc_rng_seed(&rng, 3);
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 6, -1, &rng, &plan), RC_OK);
  const double replayed = replay_drawn(f, plan.plan, 6);
  assert_close(plan.predicted_summed_risk, replayed, 1e-12, 1e-12);
  assert_true(replayed > 0.0); /* the draws carry risk: the check is not 0 == 0 */
  rc_rng_seed(&rng, 3); /* and the search replays exactly */
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 6, -1, &rng, &again), RC_OK);
  assert_same_plan(&plan, &again);
}

static void two_search_threads_see_the_same_draws(void **state) {
  fixture_t *f = *state;
  uncertain_fixture(f, 0.1);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 400;
  rc_status_t st;
  rc_parallel_t *par = rc_parallel_create(&cfg, 2, &f->scenario.system, RC_INTEGRATOR_CVODE, 4,
                                          f->arena, f->arena_size, &st);
  assert_non_null(par);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, 8);
  assert_int_equal(rc_parallel_plan(par, &f->root, &f->mission, 6, -1, &rng, &plan), RC_OK);
  assert_close(plan.predicted_summed_risk, replay_drawn(f, plan.plan, 6), 1e-12, 1e-12);
  rc_parallel_destroy(par);
}

/* --- The simulator --- */

static void the_true_vehicle_draws_its_own_speed_from_the_truth_stream(void **state) {
  (void)state;
  rc_scenario_t s;
  rc_scenario_default(&s);
  s.speed_sd_fraction = 0.1;
  rc_mission_t m;
  assert_int_equal(rc_scenario_mission(&s, &m), RC_OK);
  double speed[2][3];
  for (int run = 0; run < 2; run++) {
    rc_status_t st;
    rc_sim_t *sim = rc_sim_create(&s.system, 20, RC_SIM_MONITOR_PF, NULL, &st);
    assert_non_null(sim);
    assert_int_equal(rc_sim_set_demand_model(sim, RC_DEMAND_MODELS), RC_E_INVALID_ARG);
    assert_int_equal(rc_sim_start(sim, 9, NULL), RC_OK);
    for (size_t t = 0; t < 3; t++) {
      rc_sim_decision_t d;
      rc_sim_step_t out;
      assert_int_equal(rc_sim_step(sim, RC_SIM_STANDARD, NULL, &m, t, &d, &out), RC_OK);
      speed[run][t] = out.speed_mps;
      assert_true(out.speed_mps != m.speed_mps[t]);
      assert_close(out.power_kw, rc_mission_demand_at(&m, out.speed_mps).stage[0], 1e-15,
                   0.0);
    }
    rc_sim_destroy(sim);
  }
  assert_memory_equal(speed[0], speed[1], sizeof speed[0]);
}

/* --- Sea states --- */

static const double sea_weights[] = {0.6, 0.3, 0.1}, sea_factors[] = {1.0, 1.06, 1.12};

static rc_mission_t sea_mission(void) {
  rc_mission_t m = reference_mission();
  assert_int_equal(rc_mission_set_sea_states(&m, sea_weights, sea_factors, 3), RC_OK);
  return m;
}

static void sea_states_follow_the_weights_and_last_the_whole_mission(void **state) {
  (void)state;
  rc_mission_t m = sea_mission();
  assert_true(rc_mission_uncertain(&m, 0) && rc_mission_step_uncertain(&m, m.steps - 1));
  rc_mission_draw(&m, 2024, 0);
  size_t count[3] = {0, 0, 0}, moved = 0;
  for (size_t i = 0; i < SAMPLES; i++) {
    const size_t k = rc_demand_sea_state(&m, i);
    assert_true(k < 3);
    count[k]++;
    for (size_t t = 0; t < m.steps; t++) { /* the same state, its factor, at every step */
      assert_true(rc_demand_speed(&m, i, t) == sea_factors[k] * m.speed_mps[t]);
    }
    assert_int_equal(rc_demand_sea_state(&m, i), k);
    rc_mission_t other = m;
    rc_mission_draw(&other, 2025, 0);
    moved += rc_demand_sea_state(&other, i) != k;
  }
  for (size_t k = 0; k < 3; k++) { /* binomial: within 4 standard errors */
    const double p = sea_weights[k];
    assert_close((double)count[k] / SAMPLES, p, 0.0, 4.0 * sqrt(p * (1.0 - p) / SAMPLES));
  }
  assert_true(moved > SAMPLES / 4); /* another key, other states */
  /* the fastest keyed draw of each step is its fastest state's */
  rc_mission_draw(&m, 2024, 50);
  for (size_t t = 0; t < m.steps; t++) {
    assert_true(m.demand_max[t].stage[0] <= m.demand_bound[t].stage[0]);
    assert_true(m.demand_max[t].stage[0] > m.demand[t].stage[0]);
  }
}

static void sea_states_scale_the_normal_draws(void **state) {
  (void)state;
  rc_mission_t m = sea_mission();
  double sd[RC_MAX_STEPS] = {0.0};
  sd[2] = 0.3;
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_OK);
  rc_mission_draw(&m, 77, 0);
  for (size_t i = 0; i < 200; i++) {
    const double f = sea_factors[rc_demand_sea_state(&m, i)];
    const double z = rc_demand_normal(77, i, 2);
    assert_true(rc_demand_speed(&m, i, 2) == fmax(0.0, f * (m.speed_mps[2] + 0.3 * z)));
    assert_true(rc_demand_speed(&m, i, 3) == f * m.speed_mps[3]);
  }
  const double top = 1.12 * (m.speed_mps[2] + RC_DEMAND_Z_MAX * 0.3);
  assert_close(m.demand_bound[2].stage[0], rc_mission_demand_at(&m, top).stage[0],
               1e-15, 0.0);
}

static void sea_states_are_validated_and_removed_by_count_0(void **state) {
  (void)state;
  rc_mission_t m = reference_mission();
  const rc_mission_t known = m;
  double w[RC_MAX_SEA_STATES + 1], f[RC_MAX_SEA_STATES + 1];
  for (size_t k = 0; k <= RC_MAX_SEA_STATES; k++) {
    w[k] = 1.0;
    f[k] = 1.0;
  }
  assert_int_equal(rc_mission_set_sea_states(&m, w, f, RC_MAX_SEA_STATES + 1), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_set_sea_states(&m, NULL, f, 2), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_set_sea_states(&m, w, NULL, 2), RC_E_INVALID_ARG);
  assert_int_equal(rc_mission_set_sea_states(NULL, w, f, 2), RC_E_INVALID_ARG);
  rc_mission_t unbuilt = m; /* no chain: no demand to scale */
  unbuilt.stages = 0;
  assert_int_equal(rc_mission_set_sea_states(&unbuilt, w, f, 2), RC_E_INVALID_ARG);
  const double bad_w[] = {0.0, -1.0, NAN, INFINITY, 2 * RC_SEA_WEIGHT_MAX};
  for (size_t b = 0; b < sizeof bad_w / sizeof bad_w[0]; b++) {
    w[1] = bad_w[b];
    assert_int_equal(rc_mission_set_sea_states(&m, w, f, 2), RC_E_INVALID_ARG);
  }
  w[1] = 1.0;
  const double bad_f[] = {0.0, -0.5, NAN, RC_SEA_FACTOR_MAX + 1e-9};
  for (size_t b = 0; b < sizeof bad_f / sizeof bad_f[0]; b++) {
    f[0] = bad_f[b];
    assert_int_equal(rc_mission_set_sea_states(&m, w, f, 2), RC_E_INVALID_ARG);
  }
  assert_memory_equal(&m, &known, sizeof m);
  f[0] = RC_SEA_FACTOR_MAX; /* the bound itself is allowed; fast states clamp */
  assert_int_equal(rc_mission_set_sea_states(&m, w, f, RC_MAX_SEA_STATES), RC_OK);
  assert_true(m.sea_cdf[RC_MAX_SEA_STATES - 1] == 1.0);
  assert_int_equal(rc_mission_set_sea_states(&m, NULL, NULL, 0), RC_OK);
  assert_false(rc_mission_uncertain(&m, 0));
  for (size_t t = 0; t < m.steps; t++) {
    assert_memory_equal(&m.demand_bound[t], &m.demand[t], sizeof m.demand[t]);
  }
}

static void the_mean_model_takes_the_weighted_mean_factor(void **state) {
  (void)state;
  const rc_mission_t m = sea_mission();
  const double mean = 0.6 * 1.0 + 0.3 * 1.06 + 0.1 * 1.12;
  assert_close(rc_mission_mean_sea_factor(&m), mean, 1e-15, 0.0);
  rc_mission_t planned;
  rc_mission_mean(&planned, &m);
  assert_int_equal(planned.sea_states, 0);
  assert_false(rc_mission_uncertain(&planned, 0));
  for (size_t t = 0; t < m.steps; t++) {
    assert_close(planned.speed_mps[t], mean * m.speed_mps[t], 1e-15, 0.0);
    const rc_demand_t want = rc_mission_demand_at(&m, planned.speed_mps[t]);
    assert_memory_equal(&planned.demand[t], &want, sizeof want);
    assert_memory_equal(&planned.demand_max[t], &want, sizeof want);
  }
}

static void the_true_vehicle_keeps_one_sea_state_for_its_mission(void **state) {
  (void)state;
  rc_scenario_t s;
  rc_scenario_default(&s);
  rc_mission_t m = reference_mission();
  const double w[] = {1.0, 1.0}, f[] = {1.0, 1.2};
  assert_int_equal(rc_mission_set_sea_states(&m, w, f, 2), RC_OK);
  int seen[2] = {0, 0};
  for (uint64_t seed = 1; seed <= 16; seed++) {
    rc_status_t st;
    rc_sim_t *sim = rc_sim_create(&s.system, 10, RC_SIM_MONITOR_PF, NULL, &st);
    assert_non_null(sim);
    assert_int_equal(rc_sim_start(sim, seed, NULL), RC_OK);
    double factor = 0.0;
    for (size_t t = 0; t < 4; t++) {
      rc_sim_decision_t d;
      rc_sim_step_t out;
      assert_int_equal(rc_sim_step(sim, RC_SIM_STANDARD, NULL, &m, t, &d, &out), RC_OK);
      const double here = out.speed_mps / m.speed_mps[t];
      assert_true(t == 0 || fabs(here - factor) < 1e-12); /* persistent */
      factor = here;
    }
    assert_true(fabs(factor - 1.0) < 1e-12 || fabs(factor - 1.2) < 1e-12);
    seen[factor > 1.1]++;
    rc_sim_destroy(sim);
  }
  assert_true(seen[0] > 0 && seen[1] > 0); /* 2^-15 odds of one state in 16 fair draws */
}

static void demand_model_names_parse_back_and_unknown_ones_are_refused(void **state) {
  (void)state;
  for (int k = 0; k < RC_DEMAND_MODELS; k++) {
    rc_demand_model_t got = RC_DEMAND_MODELS;
    assert_int_equal(rc_demand_model_parse(rc_demand_model_name((rc_demand_model_t)k), &got),
                     RC_OK);
    assert_int_equal(got, k);
  }
  assert_null(rc_demand_model_name(RC_DEMAND_MODELS));
  rc_demand_model_t got = RC_DEMAND_MODEL_MEAN;
  assert_int_equal(rc_demand_model_parse("median", &got), RC_E_NOT_FOUND);
  assert_int_equal(rc_demand_model_parse(NULL, &got), RC_E_NOT_FOUND);
  assert_int_equal(rc_demand_model_parse("mean", NULL), RC_E_NOT_FOUND);
  assert_int_equal(got, RC_DEMAND_MODEL_MEAN);
}

/* The true vehicle's draw may be taken without its speed: the demand is the
 * same, on a known step and on an uncertain one. */
static void a_sample_without_its_speed_is_the_same_demand(void **state) {
  (void)state;
  rc_mission_t m = reference_mission();
  double sd[RC_MAX_STEPS] = {0};
  sd[2] = 0.5;
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_OK);
  for (size_t t = 1; t <= 2; t++) { /* known, then uncertain */
    rc_rng_t a, b;
    rc_rng_seed(&a, 9);
    rc_rng_seed(&b, 9);
    double u = -1.0;
    const rc_demand_t with = rc_demand_sample(&m, t, 0, &a, &u);
    const rc_demand_t without = rc_demand_sample(&m, t, 0, &b, NULL);
    assert_memory_equal(&with, &without, sizeof with);
    assert_true(rc_rng_next(&a) == rc_rng_next(&b)); /* the same draws were taken */
    assert_true(t == 1 ? u == m.speed_mps[1] : u != m.speed_mps[2]);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(normal_draws_are_a_function_of_key_particle_and_step),
      cmocka_unit_test(a_known_step_draws_the_mission_demand_exactly),
      cmocka_unit_test(the_cubic_power_law_is_the_vessel_model),
      cmocka_unit_test(speed_sd_is_validated_and_drawn_speeds_are_clamped),
      cmocka_unit_test(keyed_draws_bound_every_particle_and_reach_the_bound),
      cmocka_unit_test(sd_zero_drawn_transitions_are_todays_exactly),
      cmocka_unit_test(each_particle_falls_short_against_its_own_demand),
      cmocka_unit_test(each_particle_degrades_under_its_own_demand),
      cmocka_unit_test(a_steps_draws_are_made_once_per_key),
      cmocka_unit_test_setup_teardown(planner_exact_returns_equal_an_independent_replay, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(two_search_threads_see_the_same_draws, setup, teardown),
      cmocka_unit_test(the_true_vehicle_draws_its_own_speed_from_the_truth_stream),
      cmocka_unit_test(sea_states_follow_the_weights_and_last_the_whole_mission),
      cmocka_unit_test(sea_states_scale_the_normal_draws),
      cmocka_unit_test(sea_states_are_validated_and_removed_by_count_0),
      cmocka_unit_test(the_mean_model_takes_the_weighted_mean_factor),
      cmocka_unit_test(the_true_vehicle_keeps_one_sea_state_for_its_mission),
      cmocka_unit_test(demand_model_names_parse_back_and_unknown_ones_are_refused),
      cmocka_unit_test(a_sample_without_its_speed_is_the_same_demand),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
