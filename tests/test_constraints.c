/* Reconfiguration constraints (reconf/constraints.h, docs/constraints.md):
 * the rules on small cases; every policy (standard, greedy, the planner in
 * all its variants, in the closed loop and alone) keeps to them on random
 * small systems, judged by a checker written here from the rules' text on
 * whole sequences; and with constraints the planner still finds the
 * optimum of the feasible sequences, found by enumerating all of them. */
#include "unit.h"

#include <stdlib.h>
#include <string.h>

#include "reconf/reconf.h"
#include "planner_fixture.h"

/* --- The checker: the rules read off whole sequences ------------------- */

static int runs_in(const rc_system_t *s, int c, size_t u) {
  return c >= 0 && rc_system_runs(s, (size_t)c, u);
}

/* The configuration at index k of the mission (k = -1: the one before). */
static int config_at(const int *seq, int previous, long k) { return k < 0 ? previous : seq[k]; }

/* Non-zero when `c` at index d, after previous and seq[0..d-1], breaks a
 * rule: a switch past max_switches, a unit stopped before min_on_steps of
 * running or started before min_off_steps off. A unit in its state since
 * before the mission has been in it long enough. */
static int breaks_rule(const rc_system_t *s, int previous, const int *seq, size_t d, int c) {
  const int last = config_at(seq, previous, (long)d - 1);
  if (last < 0 || c == last) {
    return 0;
  }
  size_t switches = 0;
  for (size_t k = 0; k < d; k++) {
    const int before = config_at(seq, previous, (long)k - 1);
    switches += before >= 0 && seq[k] != before;
  }
  if (s->max_switches > 0 && (double)switches >= s->max_switches) {
    return 1;
  }
  for (size_t u = 0; u < s->units; u++) {
    const int on = runs_in(s, last, u);
    if (on == runs_in(s, c, u)) {
      continue;
    }
    size_t run = 0;
    long k = (long)d - 1;
    while (k >= -1 && runs_in(s, config_at(seq, previous, k), u) == on) {
      run++;
      k--;
    }
    const double need = on ? s->unit[u].min_on_steps : s->unit[u].min_off_steps;
    if (k >= -1 && (double)run < need) {
      return 1;
    }
  }
  return 0;
}

/* Non-zero when seq[0..len-1] (mission steps 0..len-1, `previous` before)
 * keeps to the rules: each configuration is allowed at its step and breaks
 * no rule, unless every configuration allowed there would (maintenance
 * wins). */
static int sequence_keeps_rules(const rc_system_t *s, int previous, const int *seq, size_t len) {
  for (size_t d = 0; d < len; d++) {
    if (seq[d] < 0 || !rc_system_allowed(s, (size_t)seq[d], d)) {
      return 0;
    }
    if (!breaks_rule(s, previous, seq, d, seq[d])) {
      continue;
    }
    for (size_t a = 0; a < s->configurations; a++) {
      if (rc_system_allowed(s, a, d) && !breaks_rule(s, previous, seq, d, (int)a)) {
        return 0;
      }
    }
  }
  return 1;
}

/* Switches in seq[0..len-1] after previous. */
static size_t switches_of(int previous, const int *seq, size_t len) {
  size_t n = 0;
  for (size_t d = 0; d < len; d++) {
    n += seq[d] != config_at(seq, previous, (long)d - 1);
  }
  return n;
}

/* --- The rules on small cases ------------------------------------------ */

static size_t ref_config(const rc_system_t *s, const char *name) {
  int c = -1;
  assert_int_equal(rc_system_configuration_parse(s, name, &c), RC_OK);
  return (size_t)c;
}

static void min_on_min_off_and_switches_follow_the_rules(void **state) {
  (void)state;
  rc_system_t s;
  rc_system_reference(&s);
  rc_constraints_t k;
  rc_constraints_from_system(&k, &s);
  assert_false(k.active); /* nothing set: no rule */
  s.unit[1].min_on_steps = 3;  /* E2 */
  s.unit[1].min_off_steps = 2;
  s.max_switches = 3;
  rc_constraints_from_system(&k, &s);
  assert_true(k.active);
  const int all = (int)ref_config(&s, "E1+E2/M1+M2");
  const int e1 = (int)ref_config(&s, "E1/M1+M2");
  const int e2 = (int)ref_config(&s, "E2/M1+M2");
  rc_history_t h;
  rc_history_start(&h, all);
  assert_true(rc_constraints_permits(&k, &h, e1)); /* E2 has run since before */
  rc_history_push(&k, &h, e1);                      /* switch 1: E2 stops */
  assert_int_equal(h.switches, 1);
  assert_int_equal(h.run[1], 1);
  assert_false(rc_constraints_permits(&k, &h, all)); /* E2 off for 1 step only */
  assert_false(rc_constraints_permits(&k, &h, e2));
  rc_history_push(&k, &h, e1);
  assert_int_equal(h.switches, 1);
  assert_true(rc_constraints_permits(&k, &h, all));
  rc_history_push(&k, &h, all); /* switch 2: E2 starts */
  assert_false(rc_constraints_permits(&k, &h, e1)); /* E2 on for 1 of 3 steps */
  rc_history_push(&k, &h, all);
  rc_history_push(&k, &h, all);
  assert_true(rc_constraints_permits(&k, &h, e1));
  rc_history_push(&k, &h, e1); /* switch 3: the last */
  rc_history_push(&k, &h, e1);
  rc_history_push(&k, &h, e1);
  assert_false(rc_constraints_permits(&k, &h, all)); /* no switch left */
  assert_true(rc_constraints_permits(&k, &h, e1));   /* staying is no switch */
  /* The filter keeps what is permitted, or everything when nothing is. */
  uint16_t allowed[RC_MAX_CONFIGURATIONS], out[RC_MAX_CONFIGURATIONS];
  const size_t n = rc_system_allowed_list(&s, 0, allowed);
  assert_int_equal(rc_constraints_filter(&k, &h, allowed, n, out), 1);
  assert_int_equal(out[0], e1);
  const uint16_t without_e1[2] = {(uint16_t)all, (uint16_t)e2};
  assert_int_equal(rc_constraints_filter(&k, &h, without_e1, 2, out), 2); /* maintenance wins */
  assert_int_equal(rc_constraints_pick(&k, &h, without_e1, 2, e2), e2);
  assert_int_equal(rc_constraints_pick(&k, &h, allowed, n, all), e1); /* stay */
}

static void a_history_without_a_previous_configuration_permits_everything(void **state) {
  (void)state;
  rc_system_t s;
  rc_system_reference(&s);
  s.unit[0].min_on_steps = 5;
  s.max_switches = 1;
  rc_constraints_t k;
  rc_constraints_from_system(&k, &s);
  rc_history_t h;
  rc_history_start(&h, -1);
  for (size_t c = 0; c < s.configurations; c++) {
    assert_true(rc_constraints_permits(&k, &h, (int)c));
  }
  rc_history_push(&k, &h, 0); /* the first step is no switch */
  assert_int_equal(h.switches, 0);
  uint16_t seq[4] = {0, 8, 8, 0};
  const uint16_t *lists[4];
  size_t counts[4];
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  for (size_t d = 0; d < 4; d++) {
    lists[d] = allowed;
    counts[d] = rc_system_allowed_list(&s, 0, allowed);
  }
  rc_history_start(&h, -1);
  assert_false(rc_constraints_sequence_ok(&k, &h, seq, 4, lists, counts)); /* two switches */
  assert_int_equal(rc_constraints_repair(&k, &h, seq, 4, lists, counts), 1);
  assert_true(rc_constraints_sequence_ok(&k, &h, seq, 4, lists, counts));
  assert_int_equal(seq[3], 8); /* it stays */
}

static void constraints_change_the_fingerprint_only_when_set(void **state) {
  (void)state;
  rc_system_t s;
  rc_system_reference(&s);
  const uint64_t plain = rc_system_fingerprint(&s);
  s.unit[2].min_off_steps = 2;
  const uint64_t with_min_off = rc_system_fingerprint(&s);
  assert_true(with_min_off != plain);
  s.unit[2].min_off_steps = 0;
  assert_true(rc_system_fingerprint(&s) == plain);
  s.max_switches = 4;
  assert_true(rc_system_fingerprint(&s) != plain);
  assert_true(rc_system_fingerprint(&s) != with_min_off);
}

/* --- Every policy on random small systems ------------------------------- */

#define SIM_N 20
#define SYSTEMS 10

/* A random system of a generator group (1 to 3 units) and a motor group (1
 * to 3), random constraints, maybe maintenance, and a random window of 5 to
 * 8 steps of the reference mission. */
static void random_case(rc_rng_t *rng, rc_scenario_t *sc, rc_mission_t *m) {
  rc_scenario_default(sc);
  fixture_group_t spec[2] = {
      {.name = "gen", .kind = &rc_kind_boost_leak, .units = 1 + rc_rng_below(rng, 3),
       .unit = {"G1", "G2", "G3"}},
      {.name = "mot", .kind = &rc_kind_eccentricity, .units = 1 + rc_rng_below(rng, 3),
       .unit = {"M1", "M2", "M3"}},
  };
  rc_system_t *s = &sc->system;
  fixture_build(s, 2, spec);
  for (size_t u = 0; u < s->units; u++) {
    s->unit[u].min_on_steps = rc_rng_below(rng, 4);
    s->unit[u].min_off_steps = rc_rng_below(rng, 4);
  }
  s->max_switches = rc_rng_below(rng, 5);
  rc_mission_t full;
  assert_int_equal(rc_scenario_mission(sc, &full), RC_OK);
  const size_t len = 5 + rc_rng_below(rng, 4);
  const size_t from = rc_rng_below(rng, (uint32_t)(full.steps - len + 1));
  *m = full;
  m->steps = len;
  memmove(m->speed_mps, full.speed_mps + from, len * sizeof m->speed_mps[0]);
  memmove(m->demand, full.demand + from, len * sizeof m->demand[0]);
  for (size_t u = 0; u < s->units; u++) {
    if (rc_rng_below(rng, 3) == 0) {
      const size_t t = rc_rng_below(rng, (uint32_t)len);
      s->maintenance[u] = (uint64_t)3 << t & ((UINT64_C(1) << len) - 1);
    }
  }
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  for (size_t t = 0; t < len; t++) {
    for (size_t u = 0; u < s->units && rc_system_allowed_list(s, t, allowed) == 0; u++) {
      s->maintenance[u] = 0; /* a group with all its units out: give them back */
    }
  }
}

static rc_parallel_t *small_planner(const rc_system_t *s, const rc_planner_config_t *cfg,
                                    void **mem) {
  const size_t bytes = 8u << 20;
  *mem = malloc(bytes);
  rc_status_t st;
  rc_parallel_t *par = rc_parallel_create(cfg, 1, s, RC_INTEGRATOR_CVODE, 4, *mem, bytes, &st);
  assert_int_equal(st, RC_OK);
  return par;
}

/* One closed-loop mission of `policy`: every applied sequence, and with
 * mctsup every plan (the steps applied so far, then the plan), keeps to the
 * rules. Returns the mission's switches. */
static size_t check_closed_loop(const rc_scenario_t *sc, const rc_mission_t *m,
                                rc_sim_policy_t policy, rc_parallel_t *par, uint64_t seed) {
  const rc_system_t *s = &sc->system;
  rc_sim_t *sim = rc_sim_create(s, SIM_N, RC_SIM_MONITOR_PF, NULL, NULL);
  assert_non_null(sim);
  assert_int_equal(rc_sim_start(sim, seed, NULL), RC_OK);
  const int previous = rc_system_standard(s);
  int applied[RC_MAX_STEPS];
  for (size_t t = 0; t < m->steps; t++) {
    rc_sim_decision_t d;
    rc_sim_step_t out;
    assert_int_equal(rc_sim_decide(sim, policy, par, m, t, &d), RC_OK);
    if (policy == RC_SIM_MCTSUP) {
      const rc_plan_t *plan = rc_sim_plan(sim);
      int whole[RC_MAX_STEPS];
      memcpy(whole, applied, t * sizeof *whole);
      for (size_t k = 0; k < plan->steps; k++) {
        whole[t + k] = plan->plan[k];
      }
      assert_int_equal(t + plan->steps, m->steps);
      assert_true(sequence_keeps_rules(s, previous, whole, m->steps));
    }
    applied[t] = d.configuration;
    assert_true(sequence_keeps_rules(s, previous, applied, t + 1));
    assert_int_equal(rc_sim_apply(sim, m, t, &d, &out), RC_OK);
  }
  rc_sim_destroy(sim);
  return switches_of(previous, applied, m->steps);
}

static void every_closed_loop_policy_keeps_to_the_constraints(void **state) {
  (void)state;
  rc_rng_t rng;
  rc_rng_seed(&rng, 2026);
  size_t switches = 0, limited = 0;
  for (int i = 0; i < SYSTEMS; i++) {
    rc_scenario_t sc;
    rc_mission_t m;
    random_case(&rng, &sc, &m);
    rc_planner_config_t cfg;
    rc_planner_config_default(&cfg, SIM_N);
    cfg.iterations = 150;
    cfg.improve_kicks = 4;
    cfg.improve_kick_share = 0.0; /* a count of restarts, no work bound */
    void *mem;
    rc_parallel_t *par = small_planner(&sc.system, &cfg, &mem);
    for (int p = 0; p < RC_SIM_POLICIES; p++) {
      const size_t n = check_closed_loop(&sc, &m, (rc_sim_policy_t)p, par, 100 + (uint64_t)i);
      switches += n;
      limited += sc.system.max_switches > 0 && (double)n == sc.system.max_switches;
    }
    rc_parallel_destroy(par);
    free(mem);
  }
  /* The policies did switch, and some used up their limit: the rules were at work. */
  assert_true(switches > 0);
  assert_true(limited > 0);
}

/* The checker is not lenient: the same policies on the same systems with
 * the constraints left out break them. */
static void policies_without_the_constraints_break_them(void **state) {
  (void)state;
  rc_rng_t rng;
  rc_rng_seed(&rng, 2026);
  size_t broken = 0;
  for (int i = 0; i < SYSTEMS; i++) {
    rc_scenario_t sc;
    rc_mission_t m;
    random_case(&rng, &sc, &m);
    rc_system_t free_sys = sc.system;
    for (size_t u = 0; u < free_sys.units; u++) {
      free_sys.unit[u].min_on_steps = free_sys.unit[u].min_off_steps = 0;
    }
    free_sys.max_switches = 0;
    rc_sim_t *sim = rc_sim_create(&free_sys, SIM_N, RC_SIM_MONITOR_PF, NULL, NULL);
    assert_int_equal(rc_sim_start(sim, 100 + (uint64_t)i, NULL), RC_OK);
    int applied[RC_MAX_STEPS];
    for (size_t t = 0; t < m.steps; t++) {
      rc_sim_decision_t d;
      rc_sim_step_t out;
      assert_int_equal(rc_sim_step(sim, RC_SIM_GREEDY, NULL, &m, t, &d, &out), RC_OK);
      applied[t] = d.configuration;
    }
    broken += !sequence_keeps_rules(&sc.system, rc_system_standard(&sc.system), applied, m.steps);
    rc_sim_destroy(sim);
  }
  assert_true(broken > 0);
}

/* The planner alone, in every variant that chooses configurations
 * differently, from a given history in mid-mission: the plan, and every
 * alternative the root explains, keep to the rules. */
static void every_planner_variant_keeps_to_the_constraints(void **state) {
  (void)state;
  rc_rng_t rng;
  rc_rng_seed(&rng, 77);
  for (int i = 0; i < SYSTEMS; i++) {
    rc_scenario_t sc;
    rc_mission_t m;
    random_case(&rng, &sc, &m);
    const rc_system_t *s = &sc.system;
    rc_powerchain_t *pc = rc_powerchain_create(s, SIM_N);
    const rc_model_t model = rc_powerchain_model(pc);
    const rc_constraints_t *k = rc_powerchain_constraints(pc);
    fixture_set_t root;
    fixture_set(&root, s, SIM_N, 0);
    assert_int_equal(rc_particles_sample_prior(&root.set, SIM_N, s, &rng), RC_OK);
    /* A random admitted prefix of 2 steps, then plan the rest. */
    const int previous = rc_system_standard(s);
    int seq[RC_MAX_STEPS];
    rc_history_t h;
    rc_history_start(&h, previous);
    uint16_t allowed[RC_MAX_CONFIGURATIONS];
    for (size_t t = 0; t < 2; t++) {
      const size_t n = rc_system_allowed_list(s, t, allowed);
      const int c = allowed[rc_rng_below(&rng, (uint32_t)n)];
      seq[t] = k != NULL ? rc_constraints_pick(k, &h, allowed, n, c) : c;
      if (k != NULL) {
        rc_history_push(k, &h, seq[t]);
      }
      assert_int_equal(rc_powerchain_transition(pc, &root.set, &root.set, (size_t)seq[t],
                                                &m.demand[t]),
                       RC_OK);
    }
    for (int variant = 0; variant < 8; variant++) {
      rc_planner_config_t cfg;
      rc_planner_config_default(&cfg, SIM_N);
      cfg.rollout_particles = SIM_N;
      cfg.iterations = 120;
      cfg.explain = 1;
      cfg.rollout = (rc_rollout_policy_t)(variant % RC_ROLLOUT_POLICIES);
      cfg.answer = variant == 4 ? RC_ANSWER_MOST_VISITED : RC_ANSWER_BEST_SEQUENCE;
      cfg.improve = variant == 5 ? RC_IMPROVE_NONE : RC_IMPROVE_LOCAL;
      cfg.greedy_seed = variant != 6;
      cfg.improve_kicks = variant == 7 ? 8 : 0;
      cfg.improve_kick_share = 0.0; /* a count of restarts, no work bound */
      cfg.change_penalty = variant == 3 ? 0.01 : 0.0;
      const size_t bytes = 8u << 20;
      void *mem = malloc(bytes);
      rc_status_t st;
      rc_planner_t *p = rc_planner_create(&cfg, &model, &model, mem, bytes, &st);
      assert_int_equal(st, RC_OK);
      rc_rng_t prng;
      rc_rng_seed(&prng, (uint64_t)variant);
      rc_plan_t *plan = malloc(sizeof *plan);
      if (k != NULL) {
        assert_int_equal(rc_planner_set_history(p, &h), RC_OK);
      }
      assert_int_equal(rc_planner_plan(p, &root.set, &m, 2, seq[1], &prng, plan), RC_OK);
      for (size_t d = 0; d < plan->steps; d++) {
        seq[2 + d] = plan->plan[d];
      }
      assert_true(sequence_keeps_rules(s, previous, seq, m.steps));
      rc_alternative_t alt[RC_MAX_CONFIGURATIONS];
      const size_t n = rc_planner_root_alternatives(p, alt, RC_MAX_CONFIGURATIONS);
      assert_true(n >= 1);
      for (size_t a = 0; a < n; a++) {
        seq[2] = alt[a].configuration;
        assert_true(sequence_keeps_rules(s, previous, seq, 3));
      }
      free(plan);
      free(mem);
    }
    fixture_set_free(&root);
    rc_powerchain_destroy(pc);
  }
}

static void a_history_that_is_not_the_previous_configuration_is_refused(void **state) {
  fixture_t *f = *state;
  f->scenario.system.unit[0].min_on_steps = 2;
  fixture_prepare(f);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.rollout_particles = PARTICLES;
  cfg.iterations = 20;
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, &f->model, f->arena, f->arena_size, &st);
  assert_non_null(p);
  rc_history_t h;
  rc_history_start(&h, 0);
  assert_int_equal(rc_planner_set_history(p, &h), RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  static rc_plan_t plan;
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 0, 8, &rng, &plan),
                   RC_E_INVALID_ARG);
  h.last = (int)f->scenario.system.configurations;
  assert_int_equal(rc_planner_set_history(p, &h), RC_E_INVALID_ARG);
  assert_int_equal(rc_planner_set_history(NULL, &h), RC_E_INVALID_ARG);
}

/* With the mission's switches used up only the standard configuration may
 * follow, over 16 steps (more than the exact solution holds, so the tree
 * and the local search run): every restart's kick is undone by the rules,
 * costs no particle step and so passes the work bound; the restarts stop
 * after a few such kicks in a row instead of running all improve_kicks. */
static void restarts_stop_when_the_rules_leave_no_room(void **state) {
  fixture_t *f = *state;
  f->scenario.system.max_switches = 2;
  fixture_prepare(f);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.rollout_particles = PARTICLES;
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, &f->model, f->arena, f->arena_size, &st);
  assert_non_null(p);
  const int standard = rc_system_standard(&f->scenario.system);
  rc_history_t h;
  rc_history_start(&h, standard);
  h.switches = 2;
  assert_int_equal(rc_planner_set_history(p, &h), RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  static rc_plan_t plan;
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, 0, standard, &rng, &plan), RC_OK);
  for (size_t k = 0; k < plan.steps; k++) {
    assert_int_equal(plan.plan[k], standard);
  }
  assert_false(plan.stats.exact);
  assert_true(plan.predicted_summed_risk > 0.0); /* a loss left, so the restarts do run */
  assert_true(plan.stats.improve_kicks > 0);
  assert_true(plan.stats.improve_kicks <= 64);
  assert_true(plan.stats.improve_kicks < cfg.improve_kicks);
}

/* --- Optimality against every feasible sequence ------------------------- */

#define PREFIX 12
#define TAIL 4

/* With E1 stopped at step 12 (after 11 steps of the standard configuration),
 * min_on/min_off of 2 on every unit and 3 switches per mission, the planner
 * from step 12 reaches the least summed risk over every feasible sequence
 * of the last 4 steps, enumerated and replayed one by one. */
static void the_constrained_plan_is_the_feasible_optimum(void **state) {
  fixture_t *f = *state;
  rc_system_t *s = &f->scenario.system;
  for (size_t u = 0; u < s->units; u++) {
    s->unit[u].min_on_steps = 2;
    s->unit[u].min_off_steps = 2;
  }
  s->max_switches = 3;
  fixture_prepare(f);
  advance_standard(f, PREFIX);
  const int standard = rc_system_standard(s);
  int seq[RC_MAX_STEPS];
  for (size_t t = 0; t < PREFIX; t++) {
    seq[t] = standard;
  }
  seq[PREFIX - 1] = (int)ref_config(s, "E2/M1+M2"); /* one switch, E1 off for 1 step */
  const rc_constraints_t *k = rc_powerchain_constraints(f->prop);
  assert_non_null(k);
  rc_history_t h;
  rc_history_start(&h, standard);
  for (size_t t = 0; t < PREFIX; t++) {
    rc_history_push(k, &h, seq[t]);
  }
  double best = INFINITY, unconstrained = INFINITY;
  size_t feasible = 0, total = 0;
  int tail[TAIL];
  for (size_t code = 0; code < 9 * 9 * 9 * 9; code++) {
    size_t x = code;
    for (size_t d = 0; d < TAIL; d++, x /= 9) {
      tail[d] = (int)(x % 9);
      seq[PREFIX + d] = tail[d];
    }
    total++;
    const double loss = replay_loss(f, tail, PREFIX, seq[PREFIX - 1], 0, 0.0);
    unconstrained = loss < unconstrained ? loss : unconstrained;
    if (sequence_keeps_rules(s, standard, seq, PREFIX + TAIL)) {
      feasible++;
      best = loss < best ? loss : best;
    }
  }
  assert_true(feasible > 0 && feasible < total);
  assert_true(best > 0.0);
  assert_true(best > unconstrained + 1e-6); /* the constraints cost something here */
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = 2000;
  rc_powerchain_t *roll = rc_powerchain_create(s, cfg.rollout_particles);
  const rc_model_t roll_model = rc_powerchain_model(roll);
  rc_status_t st;
  rc_planner_t *p = rc_planner_create(&cfg, &f->model, &roll_model, f->arena, f->arena_size, &st);
  assert_non_null(p);
  assert_int_equal(rc_planner_set_history(p, &h), RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, 3);
  static rc_plan_t plan;
  assert_int_equal(rc_planner_plan(p, &f->root, &f->mission, PREFIX, seq[PREFIX - 1], &rng, &plan),
                   RC_OK);
  for (size_t d = 0; d < TAIL; d++) {
    seq[PREFIX + d] = plan.plan[d];
  }
  assert_true(sequence_keeps_rules(s, standard, seq, PREFIX + TAIL));
  assert_close(plan.predicted_summed_risk, best, 0.0, 1e-9);
  rc_powerchain_destroy(roll);
}

/* The picks and pushes at the edges: an empty list, no preference, a
 * history broken by a step without a configuration (its switches kept), a
 * minimum past a mission's length (it cannot count more than 64 steps). */
static void picks_and_pushes_at_the_edges_of_the_rules(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  sys.max_switches = 2.0;
  sys.unit[2].min_on_steps = 1000.0; /* M1: clamped to 64 */
  assert_true(rc_constraints_any(&sys));
  rc_constraints_t k;
  rc_constraints_from_system(&k, &sys);
  assert_int_equal(k.min_on[2], RC_MAX_STEPS);
  rc_history_t h;
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t n = rc_system_allowed_list(&sys, 0, allowed);
  const int standard = rc_system_standard(&sys);
  rc_history_start(&h, standard);
  assert_int_equal(rc_constraints_pick(&k, &h, allowed, 0, standard), -1);
  assert_int_equal(rc_constraints_filter(&k, &h, allowed, 0, NULL), 0);
  assert_int_equal(rc_constraints_pick(&k, &h, allowed, n, -1), standard); /* stays */
  int e1_m2 = -1;
  assert_int_equal(rc_system_configuration_parse(&sys, "E1/M2", &e1_m2), RC_OK);
  rc_history_push(&k, &h, e1_m2); /* M1 stops: allowed, it ran since before the mission */
  assert_int_equal(h.switches, 1);
  rc_history_push(&k, &h, -1); /* a step with nothing: the run lengths restart */
  assert_int_equal(h.last, -1);
  assert_int_equal(h.switches, 1);
  /* with nothing before, any configuration is permitted; the preferred one
   * when it is listed, else the first listed */
  assert_true(rc_constraints_permits(&k, &h, standard));
  assert_int_equal(rc_constraints_pick(&k, &h, allowed, n, standard), standard);
  assert_int_equal(rc_constraints_pick(&k, &h, allowed + 1, n - 1, allowed[0]), allowed[1]);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(min_on_min_off_and_switches_follow_the_rules),
      cmocka_unit_test(a_history_without_a_previous_configuration_permits_everything),
      cmocka_unit_test(constraints_change_the_fingerprint_only_when_set),
      cmocka_unit_test(every_closed_loop_policy_keeps_to_the_constraints),
      cmocka_unit_test(policies_without_the_constraints_break_them),
      cmocka_unit_test(every_planner_variant_keeps_to_the_constraints),
      cmocka_unit_test(picks_and_pushes_at_the_edges_of_the_rules),
      cmocka_unit_test_setup_teardown(restarts_stop_when_the_rules_leave_no_room, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(a_history_that_is_not_the_previous_configuration_is_refused,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(the_constrained_plan_is_the_feasible_optimum, setup,
                                      teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
