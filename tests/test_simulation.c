/* The closed-loop simulation (reconf/simulation.h): each policy's steps
 * equal the same loop spelt out with the library's parts and the documented
 * streams; the planner's decision is rc_parallel_plan's on the estimate; a
 * caller's estimate replaces the prior sample; out-of-order and bad calls
 * are refused. */
#include "unit.h"

#include <stdlib.h>
#include <string.h>

#include "reconf/reconf.h"
#include "system_fixture.h"

#define N 30

/* The reference scenario and its mission. */
static void reference(rc_scenario_t *sc, rc_mission_t *m) {
  rc_scenario_default(sc);
  assert_int_equal(rc_scenario_mission(sc, m), RC_OK);
}

/* The standard policy with no monitor, spelt out: the prior sample of the
 * seed (the default kind, RC_DEFAULT_PARTICLE_SET) propagated under the
 * fallback, risk after each step. */
static void standard_without_monitor_is_the_propagated_prior(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_mission_t m;
  reference(&sc, &m);
  rc_sim_t *sim = rc_sim_create(&sc.system, N, RC_SIM_MONITOR_NONE, NULL, NULL);
  assert_non_null(sim);
  assert_int_equal(rc_sim_start(sim, 7, NULL), RC_OK);
  assert_null(rc_sim_truth(sim));

  fixture_set_t set;
  fixture_set(&set, &sc.system, N, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 7);
  assert_int_equal(
      rc_lowdisc_sample_prior(&set.set, N, &sc.system, RC_DEFAULT_PARTICLE_SET, &rng), RC_OK);
  rc_powerchain_t *pc = rc_powerchain_create(&sc.system, N);
  double summed = 0.0;
  for (size_t t = 0; t < m.steps; t++) {
    rc_sim_decision_t d;
    rc_sim_step_t out;
    assert_int_equal(rc_sim_step(sim, RC_SIM_STANDARD, NULL, &m, t, &d, &out), RC_OK);
    const int c = rc_system_fallback(&sc.system, t);
    assert_int_equal(d.configuration, c);
    assert_string_equal(d.status, "planned");
    assert_int_equal(out.true_short, -1);
    assert_int_equal(rc_powerchain_transition(pc, &set.set, &set.set, (size_t)c, &m.demand[t]),
                     RC_OK);
    const double risk = rc_powerchain_risk(&sc.system, &set.set, (size_t)c, &m.demand[t]);
    assert_true(out.risk == risk);
    summed += risk;
  }
  assert_true(fixture_checksum(rc_sim_estimate(sim)) == fixture_checksum(&set.set));
  rc_sim_summary_t s;
  rc_sim_summary(sim, &s);
  assert_int_equal(s.steps, m.steps);
  assert_true(s.summed_risk == summed);
  assert_true(summed > 0.0); /* the reference's last step has risk */
  assert_int_equal(s.success, 0);
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
  rc_sim_destroy(sim);
}

/* Greedy with the particle filter, spelt out: a random prior estimate
 * (asked for: the default is Sobol, above), the true vehicle from the truth
 * stream, read with it, the filter on the monitor stream. */
static void greedy_with_filter_follows_the_documented_streams(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_mission_t m;
  reference(&sc, &m);
  const uint64_t seed = 11;
  rc_sim_t *sim = rc_sim_create(&sc.system, N, RC_SIM_MONITOR_PF, NULL, NULL);
  assert_non_null(sim);
  assert_int_equal(rc_sim_set_particle_set(sim, RC_PARTICLE_SET_RANDOM), RC_OK);
  assert_int_equal(rc_sim_start(sim, seed, NULL), RC_OK);

  fixture_set_t est, truth, scratch;
  fixture_set(&est, &sc.system, N, 0);
  fixture_set(&truth, &sc.system, 1, 0);
  fixture_set(&scratch, &sc.system, N, 0);
  rc_rng_t rng, truth_rng, monitor_rng;
  rc_rng_seed(&rng, seed);
  rc_rng_seed(&truth_rng, seed ^ RC_SIM_TRUTH_STREAM);
  rc_rng_seed(&monitor_rng, seed ^ RC_SIM_MONITOR_STREAM);
  assert_int_equal(rc_particles_sample_prior(&est.set, N, &sc.system, &rng), RC_OK);
  assert_int_equal(rc_particles_sample_prior(&truth.set, 1, &sc.system, &truth_rng), RC_OK);
  rc_powerchain_t *pc = rc_powerchain_create(&sc.system, N);
  rc_powerchain_t *truth_pc = rc_powerchain_create(&sc.system, 1);
  rc_monitor_params_t mp;
  rc_monitor_params_default(&mp);
  rc_filter_t *filter = rc_filter_create(&mp, &sc.system, pc, N);
  assert_int_equal(rc_filter_start(filter, &est.set), RC_OK);
  size_t shorts = 0;
  for (size_t t = 0; t < m.steps; t++) {
    rc_sim_decision_t d;
    rc_sim_step_t out;
    assert_int_equal(rc_sim_step(sim, RC_SIM_GREEDY, NULL, &m, t, &d, &out), RC_OK);
    int c = -1;
    assert_int_equal(
        rc_greedy_choose(pc, &est.set, &m.demand[t], t, &scratch.set, &c, NULL), RC_OK);
    assert_int_equal(d.configuration, c);
    assert_int_equal(
        rc_powerchain_transition(truth_pc, &truth.set, &truth.set, (size_t)c, &m.demand[t]),
        RC_OK);
    const int is_short = rc_powerchain_is_short(&sc.system, &truth.set, 0, (size_t)c, &m.demand[t]);
    assert_int_equal(out.true_short, is_short);
    shorts += (size_t)is_short;
    double reading[RC_MAX_STATE_DIM];
    rc_monitor_read(&mp, &sc.system, &truth.set, 0, &truth_rng, reading);
    assert_int_equal(rc_filter_step(filter, &est.set, c, &m.demand[t], reading, &monitor_rng),
                     RC_OK);
    assert_true(out.risk == rc_powerchain_risk(&sc.system, &est.set, (size_t)c, &m.demand[t]));
  }
  assert_true(fixture_checksum(rc_sim_estimate(sim)) == fixture_checksum(&est.set));
  assert_true(fixture_checksum(rc_sim_truth(sim)) == fixture_checksum(&truth.set));
  rc_sim_summary_t s;
  rc_sim_summary(sim, &s);
  assert_int_equal(s.short_steps, shorts);
  assert_int_equal(s.success, shorts == 0);
  rc_filter_destroy(filter);
  rc_powerchain_destroy(truth_pc);
  rc_powerchain_destroy(pc);
  fixture_set_free(&est);
  fixture_set_free(&truth);
  fixture_set_free(&scratch);
  rc_sim_destroy(sim);
}

/* The mctsup tests' planner and estimate: a one-thread planner of
 * `iterations` for sc's system in its own arena, and an estimate of N prior
 * particles drawn with seed 99 (not a run's seed: the estimate is the
 * caller's). */
typedef struct {
  void *mem;
  rc_parallel_t *par;
  fixture_set_t est;
} mctsup_fixture_t;

static void mctsup_open(mctsup_fixture_t *x, const rc_scenario_t *sc, uint64_t iterations) {
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, N);
  cfg.iterations = iterations;
  const size_t bytes = 8u << 20;
  x->mem = malloc(bytes);
  x->par = rc_parallel_create(&cfg, 1, &sc->system, RC_INTEGRATOR_CVODE, 4, x->mem, bytes, NULL);
  assert_non_null(x->par);
  fixture_set(&x->est, &sc->system, N, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 99);
  assert_int_equal(rc_particles_sample_prior(&x->est.set, N, &sc->system, &rng), RC_OK);
}

static void mctsup_close(mctsup_fixture_t *x) {
  rc_parallel_destroy(x->par);
  free(x->mem);
  fixture_set_free(&x->est);
}

/* mctsup: the planner's answer on the estimate, from a generator seeded
 * with the run's seed; the caller's estimate replaces the prior sample. */
static void mctsup_decides_as_the_planner_on_a_given_estimate(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_mission_t m;
  reference(&sc, &m);
  mctsup_fixture_t x;
  mctsup_open(&x, &sc, 200);
  rc_rng_t rng;
  rc_sim_t *sim = rc_sim_create(&sc.system, N, RC_SIM_MONITOR_NONE, NULL, NULL);
  assert_int_equal(rc_sim_start(sim, 5, &x.est.set), RC_OK);
  rc_sim_decision_t d;
  assert_int_equal(rc_sim_decide(sim, RC_SIM_MCTSUP, x.par, &m, 0, &d), RC_OK);

  rc_plan_t *plan = malloc(sizeof *plan);
  rc_rng_seed(&rng, 5);
  assert_int_equal(rc_parallel_plan(x.par, &x.est.set, &m, 0, rc_system_standard(&sc.system), &rng,
                                    plan),
                   RC_OK);
  assert_int_equal(d.configuration, plan->chosen);
  assert_int_equal(rc_sim_plan(sim)->steps, m.steps);
  for (size_t k = 0; k < m.steps; k++) {
    assert_int_equal(rc_sim_plan(sim)->plan[k], plan->plan[k]);
    assert_true(rc_sim_plan(sim)->predicted_risk[k] == plan->predicted_risk[k]);
  }
  free(plan);
  rc_sim_destroy(sim);
  mctsup_close(&x);
}

static void bad_calls_are_refused(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_mission_t m;
  reference(&sc, &m);
  rc_status_t st = RC_OK;
  assert_null(rc_sim_create(&sc.system, 0, RC_SIM_MONITOR_PF, NULL, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  assert_null(rc_sim_create(&sc.system, N, RC_SIM_MONITORS, NULL, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  rc_sim_t *sim = rc_sim_create(&sc.system, N, RC_SIM_MONITOR_PF, NULL, &st);
  assert_non_null(sim);
  rc_sim_decision_t d;
  rc_sim_step_t out;
  assert_int_equal(rc_sim_decide(sim, RC_SIM_STANDARD, NULL, &m, 0, &d), RC_E_STATE);
  fixture_set_t small;
  fixture_set(&small, &sc.system, N - 1, N - 1);
  assert_int_equal(rc_sim_start(sim, 1, &small.set), RC_E_SIZE_MISMATCH);
  fixture_set_free(&small);
  assert_int_equal(rc_sim_start(sim, 1, NULL), RC_OK);
  assert_int_equal(rc_sim_decide(sim, RC_SIM_MCTSUP, NULL, &m, 0, &d), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_decide(sim, RC_SIM_POLICIES, NULL, &m, 0, &d), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_decide(sim, RC_SIM_STANDARD, NULL, &m, 1, &d), RC_E_STATE);
  assert_int_equal(rc_sim_decide(sim, RC_SIM_STANDARD, NULL, &m, m.steps, &d), RC_E_INVALID_ARG);
  d = (rc_sim_decision_t){.configuration = (int)sc.system.configurations, .status = "x"};
  assert_int_equal(rc_sim_apply(sim, &m, 0, &d, &out), RC_E_INVALID_ARG);
  /* No configuration: nothing runs, the true vehicle is short, risk 1. */
  d.configuration = -1;
  assert_int_equal(rc_sim_apply(sim, &m, 0, &d, &out), RC_OK);
  assert_true(out.risk == 1.0);
  assert_int_equal(out.true_short, 1);
  rc_sim_summary_t s;
  rc_sim_summary(sim, &s);
  assert_int_equal(s.unplannable, 1);
  assert_int_equal(s.first_short, 1);
  assert_int_equal(rc_sim_apply(sim, &m, 0, &d, &out), RC_E_STATE);
  rc_sim_destroy(sim);
}

static void names_parse_back(void **state) {
  (void)state;
  for (int p = 0; p < RC_SIM_POLICIES; p++) {
    rc_sim_policy_t got;
    assert_int_equal(rc_sim_policy_parse(rc_sim_policy_name((rc_sim_policy_t)p), &got), RC_OK);
    assert_int_equal(got, p);
  }
  for (int k = 0; k < RC_SIM_MONITORS; k++) {
    rc_sim_monitor_t got;
    assert_int_equal(rc_sim_monitor_parse(rc_sim_monitor_name((rc_sim_monitor_t)k), &got), RC_OK);
    assert_int_equal(got, k);
  }
  rc_sim_policy_t p = RC_SIM_GREEDY;
  assert_int_equal(rc_sim_policy_parse("daemon", &p), RC_E_NOT_FOUND);
  assert_int_equal(p, RC_SIM_GREEDY);
  assert_null(rc_sim_policy_name(RC_SIM_POLICIES));
}

/* The arguments the other test leaves out, each refused without effect. */
static void null_and_out_of_range_arguments_are_refused(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_mission_t m;
  reference(&sc, &m);
  rc_status_t st = RC_OK;
  assert_null(rc_sim_create(NULL, N, RC_SIM_MONITOR_NONE, NULL, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  assert_null(rc_sim_create(&sc.system, RC_MAX_PARTICLES + 1, RC_SIM_MONITOR_NONE, NULL, NULL));
  rc_sim_destroy(NULL); /* nothing to free */
  rc_monitor_params_t params;
  rc_monitor_params_default(&params);
  rc_sim_t *sim = rc_sim_create(&sc.system, N, RC_SIM_MONITOR_PF, &params, NULL);
  assert_non_null(sim);
  assert_int_equal(rc_sim_set_particle_set(NULL, RC_PARTICLE_SET_RANDOM), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_set_particle_set(sim, RC_PARTICLE_SETS), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_set_demand_model(NULL, RC_DEMAND_MODEL_MEAN), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_set_demand_model(sim, RC_DEMAND_MODELS), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_start(NULL, 1, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_start(sim, 1, NULL), RC_OK);
  rc_sim_decision_t d;
  rc_sim_step_t out;
  assert_int_equal(rc_sim_decide(NULL, RC_SIM_STANDARD, NULL, &m, 0, &d), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_decide(sim, RC_SIM_STANDARD, NULL, &m, 0, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_decide(sim, RC_SIM_STANDARD, NULL, NULL, 0, &d), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_decide(sim, RC_SIM_STANDARD, NULL, &m, 0, &d), RC_OK);
  assert_int_equal(rc_sim_apply(NULL, &m, 0, &d, &out), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_apply(sim, &m, 0, NULL, &out), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_apply(sim, &m, 0, &d, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_sim_apply(sim, NULL, 0, &d, &out), RC_E_INVALID_ARG);
  rc_sim_summary_t s;
  rc_sim_summary(sim, &s);
  assert_int_equal(s.steps, 0); /* none of the refused calls took a step */
  assert_int_equal(rc_sim_step(sim, RC_SIM_STANDARD, NULL, &m, 1, &d, &out), RC_E_STATE);
  rc_sim_destroy(sim);
  /* names out of range, and parses with nowhere to write */
  assert_null(rc_sim_monitor_name(RC_SIM_MONITORS));
  rc_sim_monitor_t mon = RC_SIM_MONITOR_PF;
  assert_int_equal(rc_sim_monitor_parse("kalman", &mon), RC_E_NOT_FOUND);
  assert_int_equal(rc_sim_monitor_parse(NULL, &mon), RC_E_NOT_FOUND);
  assert_int_equal(rc_sim_monitor_parse("pf", NULL), RC_E_NOT_FOUND);
  assert_int_equal(mon, RC_SIM_MONITOR_PF);
  assert_int_equal(rc_sim_policy_parse("standard", NULL), RC_E_NOT_FOUND);
}

/* The planner is told the mean mission under RC_DEMAND_MODEL_MEAN, and one
 * draw of an uncertain mission (from the plan stream) otherwise: the
 * decision is rc_parallel_plan's on that mission. */
static void mctsup_is_told_the_mean_or_a_drawn_mission(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_mission_t m;
  reference(&sc, &m);
  double sd[RC_MAX_STEPS];
  for (size_t t = 0; t < m.steps; t++) {
    sd[t] = 0.3;
  }
  assert_int_equal(rc_mission_set_speed_sd(&m, sd, m.steps), RC_OK);
  mctsup_fixture_t x;
  mctsup_open(&x, &sc, 100);
  rc_rng_t rng;
  rc_plan_t *plan = malloc(sizeof *plan);
  for (int model = 0; model < RC_DEMAND_MODELS; model++) {
    rc_sim_t *sim = rc_sim_create(&sc.system, N, RC_SIM_MONITOR_NONE, NULL, NULL);
    assert_int_equal(rc_sim_set_demand_model(sim, (rc_demand_model_t)model), RC_OK);
    assert_int_equal(rc_sim_start(sim, 5, &x.est.set), RC_OK);
    rc_sim_decision_t d;
    assert_int_equal(rc_sim_decide(sim, RC_SIM_MCTSUP, x.par, &m, 0, &d), RC_OK);
    rc_mission_t told = m;
    rc_rng_seed(&rng, 5);
    if (model == RC_DEMAND_MODEL_MEAN) {
      rc_mission_mean(&told, &m);
    } else {
      rc_mission_draw(&told, rc_rng_next(&rng), N);
    }
    assert_int_equal(rc_parallel_plan(x.par, &x.est.set, &told, 0, rc_system_standard(&sc.system),
                                      &rng, plan),
                     RC_OK);
    assert_int_equal(d.configuration, plan->chosen);
    for (size_t k = 0; k < m.steps; k++) {
      assert_true(rc_sim_plan(sim)->predicted_risk[k] == plan->predicted_risk[k]);
    }
    rc_sim_destroy(sim);
  }
  free(plan);
  mctsup_close(&x);
}

/* With E1 in maintenance on the first step the standard policy runs what
 * is left and says so; with a limit of one switch, spent on that step, it
 * stays there (the constraints' pick), and the history counts the switch. */
static void standard_policy_follows_maintenance_and_constraints(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_mission_t m;
  reference(&sc, &m);
  sc.system.maintenance[0] = 1u; /* E1, step 0 */
  sc.system.max_switches = 1.0;
  rc_sim_t *sim = rc_sim_create(&sc.system, N, RC_SIM_MONITOR_NONE, NULL, NULL);
  assert_int_equal(rc_sim_start(sim, 3, NULL), RC_OK);
  rc_sim_decision_t d;
  rc_sim_step_t out;
  assert_int_equal(rc_sim_step(sim, RC_SIM_STANDARD, NULL, &m, 0, &d, &out), RC_OK);
  int e2_both = -1;
  assert_int_equal(rc_system_configuration_parse(&sc.system, "E2/M1+M2", &e2_both), RC_OK);
  assert_int_equal(d.configuration, e2_both);
  assert_string_equal(d.status, "all-units configuration not allowed");
  /* the forced switch counts (constraints.h): with a limit of one the
   * switch back to the standard configuration is not admitted, so the
   * policy stays where maintenance put it */
  for (size_t t = 1; t < 4; t++) {
    assert_int_equal(rc_sim_step(sim, RC_SIM_STANDARD, NULL, &m, t, &d, &out), RC_OK);
    assert_int_equal(d.configuration, e2_both);
    assert_string_equal(d.status, "all-units configuration not allowed");
  }
  const rc_history_t *h = rc_sim_history(sim);
  assert_int_equal(h->switches, 1);
  rc_sim_summary_t s;
  rc_sim_summary(sim, &s);
  assert_int_equal(s.steps, 4);
  rc_sim_destroy(sim);
}

/* A step on which every configuration runs a unit in maintenance has none:
 * the policy says so, the true vehicle is short, each such step counts and
 * the first stays the first. */
static void steps_that_allow_nothing_are_short_each_time(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_mission_t m;
  reference(&sc, &m);
  sc.system.maintenance[0] = sc.system.maintenance[1] = 3u; /* E1, E2: steps 0 and 1 */
  rc_sim_t *sim = rc_sim_create(&sc.system, N, RC_SIM_MONITOR_PF, NULL, NULL);
  assert_int_equal(rc_sim_start(sim, 3, NULL), RC_OK);
  for (size_t t = 0; t < 2; t++) {
    rc_sim_decision_t d;
    rc_sim_step_t out;
    assert_int_equal(rc_sim_step(sim, RC_SIM_STANDARD, NULL, &m, t, &d, &out), RC_OK);
    assert_int_equal(d.configuration, -1);
    assert_string_equal(d.status, "no allowed configuration");
    assert_int_equal(out.true_short, 1);
    assert_true(out.risk == 1.0);
  }
  rc_sim_summary_t s;
  rc_sim_summary(sim, &s);
  assert_int_equal(s.short_steps, 2);
  assert_int_equal(s.first_short, 1);
  assert_int_equal(s.unplannable, 2);
  assert_false(s.success);
  rc_sim_destroy(sim);
}

/* On a system with constraints the planner is given the history first: the
 * decision is rc_parallel_plan's after rc_parallel_set_history with the
 * mission's start. */
static void mctsup_on_a_constrained_system_plans_from_the_history(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_mission_t m;
  reference(&sc, &m);
  sc.system.max_switches = 2.0;
  mctsup_fixture_t x;
  mctsup_open(&x, &sc, 100);
  rc_rng_t rng;
  rc_sim_t *sim = rc_sim_create(&sc.system, N, RC_SIM_MONITOR_NONE, NULL, NULL);
  assert_int_equal(rc_sim_start(sim, 5, &x.est.set), RC_OK);
  rc_sim_decision_t d;
  assert_int_equal(rc_sim_decide(sim, RC_SIM_MCTSUP, x.par, &m, 0, &d), RC_OK);
  rc_history_t start;
  rc_history_start(&start, rc_system_standard(&sc.system));
  assert_int_equal(rc_parallel_set_history(x.par, &start), RC_OK);
  rc_plan_t *plan = malloc(sizeof *plan);
  rc_rng_seed(&rng, 5);
  assert_int_equal(rc_parallel_plan(x.par, &x.est.set, &m, 0, rc_system_standard(&sc.system), &rng,
                                    plan),
                   RC_OK);
  assert_int_equal(d.configuration, plan->chosen);
  for (size_t k = 0; k < m.steps; k++) {
    assert_int_equal(rc_sim_plan(sim)->plan[k], plan->plan[k]);
  }
  free(plan);
  rc_sim_destroy(sim);
  mctsup_close(&x);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(standard_without_monitor_is_the_propagated_prior),
      cmocka_unit_test(greedy_with_filter_follows_the_documented_streams),
      cmocka_unit_test(mctsup_decides_as_the_planner_on_a_given_estimate),
      cmocka_unit_test(bad_calls_are_refused),
      cmocka_unit_test(names_parse_back),
      cmocka_unit_test(null_and_out_of_range_arguments_are_refused),
      cmocka_unit_test(mctsup_is_told_the_mean_or_a_drawn_mission),
      cmocka_unit_test(standard_policy_follows_maintenance_and_constraints),
      cmocka_unit_test(steps_that_allow_nothing_are_short_each_time),
      cmocka_unit_test(mctsup_on_a_constrained_system_plans_from_the_history),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
