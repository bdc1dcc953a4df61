/* The greedy baseline (reconf/greedy.h) on any system: the least-risk
 * allowed configuration, ties by the least added degradation, then the
 * lowest index; never a configuration the step does not allow; -1 (risk 1)
 * when a step allows none; the reference gives today's choices bit for bit. */
#include "unit.h"

#include <stdlib.h>
#include <string.h>

#include "reconf/reconf.h"
#include "system_fixture.h"

/* The rule, spelled out independently: every allowed configuration's risk
 * and added degradation after one step. */
static int oracle(rc_powerchain_t *pc, const rc_particles_t *set, const rc_demand_t *demand,
                  size_t step, rc_particles_t *scratch, double *risk) {
  const rc_system_t *sys = rc_powerchain_system(pc);
  int best = -1;
  double best_risk = 1.0, best_added = 0.0;
  for (size_t c = 0; c < sys->configurations; c++) {
    if (!rc_system_allowed(sys, c, step)) {
      continue;
    }
    assert_int_equal(rc_powerchain_transition(pc, set, scratch, c, demand), RC_OK);
    const double r = rc_powerchain_risk(sys, scratch, c, demand);
    const double added = rc_greedy_added_degradation(sys, set, scratch);
    const int better = best < 0 || r < best_risk - 1e-12 ||
                       (fabs(r - best_risk) <= 1e-12 && added < best_added);
    if (better) {
      best_risk = best < 0 || r < best_risk ? r : best_risk;
      best_added = added;
      best = (int)c;
    }
  }
  *risk = best_risk;
  return best;
}

/* Recorded from today's main before the system became generic: 40 prior
 * particles of the reference (seed 11), the greedy choice applied every
 * step of the reference mission. Per step: the choice, its risk and a
 * checksum (fixture_checksum) of the set after the step. The checksums were
 * recorded again when the leak integrator began to pack the entries that
 * move into a shorter CVODE vector (engine.c), which changes the order of
 * the sums in CVODE's norms and so the last bits; the earlier ones are kept
 * and the new ones must stay within rounding of them. */
static const struct {
  int config;
  double risk;
  double checksum;
  double checksum_unpacked; /* before the packing */
} golden[16] = {
    {1, 0x0p+0, 0x1.617f72558d8acp+5, 0x1.617f72558cdd8p+5},
    {2, 0x0p+0, 0x1.646b30331751fp+5, 0x1.646b303316c47p+5},
    {1, 0x0p+0, 0x1.64e2aee6ea52ap+5, 0x1.64e2aee6e9cf9p+5},
    {8, 0x0p+0, 0x1.6c919be27d533p+5, 0x1.6c919be27cd86p+5},
    {1, 0x0p+0, 0x1.6f342891272aap+5, 0x1.6f34289126b7dp+5},
    {8, 0x0p+0, 0x1.7d64c621e2561p+5, 0x1.7d64c621e1e7fp+5},
    {2, 0x0p+0, 0x1.80718b1da03e3p+5, 0x1.80718b1d9fd55p+5},
    {8, 0x0p+0, 0x1.adf8b2e577f2cp+5, 0x1.adf8b2e5778dfp+5},
    {2, 0x0p+0, 0x1.c03384904bb5dp+5, 0x1.c03384904b555p+5},
    {8, 0x0p+0, 0x1.1f9f88cb0b299p+6, 0x1.1f9f88cb0afbp+6},
    {2, 0x0p+0, 0x1.316cc18b59ee7p+6, 0x1.316cc18b59c43p+6},
    {8, 0x0p+0, 0x1.184868c306fb4p+7, 0x1.184868c306ebcp+7},
    {2, 0x0p+0, 0x1.2ca680dad5474p+7, 0x1.2ca680dad53cap+7},
    {8, 0x0p+0, 0x1.7aad28c720dc7p+8, 0x1.7aad28c720dap+8},
    {2, 0x0p+0, 0x1.9e681a09cee1ep+8, 0x1.9e681a09cee0fp+8},
    {8, 0x1.3333333333331p-3, 0x1.3e75ce746c0eap+10, 0x1.3e75ce746c0eap+10},
};

static void reference_choices_are_todays_bit_for_bit(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  fixture_leaks_on_cvode(&sc.system);
  const rc_system_t *sys = &sc.system;
  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&sc, &mission), RC_OK);
  const size_t n = 40;
  rc_powerchain_t *pc = rc_powerchain_create(sys, n);
  assert_non_null(pc);
  fixture_set_t set, scratch;
  fixture_set(&set, sys, n, 0);
  fixture_set(&scratch, sys, n, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 11);
  assert_int_equal(rc_particles_sample_prior(&set.set, n, sys, &rng), RC_OK);
  for (size_t t = 0; t < mission.steps; t++) {
    int chosen = -2;
    double risk = -1.0;
    assert_int_equal(
        rc_greedy_choose(pc, &set.set, &mission.demand[t], t, &scratch.set, &chosen, &risk),
        RC_OK);
    assert_int_equal(chosen, golden[t].config);
    if (risk != golden[t].risk) {
      fail_msg("step %zu risk %a, today %a", t, risk, golden[t].risk);
    }
    assert_int_equal(rc_powerchain_transition(pc, &set.set, &set.set, (size_t)chosen,
                                              &mission.demand[t]),
                     RC_OK);
    if (fixture_checksum(&set.set) != golden[t].checksum) {
      fail_msg("step %zu checksum %a, today %a", t, fixture_checksum(&set.set),
               golden[t].checksum);
    }
    assert_close(golden[t].checksum, golden[t].checksum_unpacked, 1e-11, 0.0);
  }
  char name[RC_CONFIGURATION_NAME_MAX];
  assert_string_equal(rc_system_configuration_name(sys, 1, name, sizeof name), "E1/M2");
  assert_string_equal(rc_system_configuration_name(sys, 8, name, sizeof name), "E1+E2/M1+M2");
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
  fixture_set_free(&scratch);
}

/* Three gensets with a restricted list and maintenance: over a whole
 * mission (the greedy's choice applied each step) every choice is allowed
 * at its step and is the rule's choice among the allowed ones. */
static void never_picks_a_configuration_the_step_does_not_allow(void **state) {
  (void)state;
  rc_system_t sys;
  fixture_three_gensets(&sys);
  assert_int_equal(sys.configurations, 21);
  /* Forbid the standard configuration and every one with G1 and G2 alone
   * together, which the greedy would otherwise like. */
  unsigned char keep[RC_MAX_CONFIGURATIONS];
  size_t forbidden = 0;
  const size_t g12 = fixture_config(&sys, "G1+G2/M1+M2");
  for (size_t c = 0; c < sys.configurations; c++) {
    keep[c] = (unsigned char)!(sys.configuration[c].subset[0] == 0x3 ||
                              sys.configuration[c].subset[0] == 0x7);
    forbidden += !keep[c];
  }
  assert_true(sys.configuration[g12].subset[0] == 0x3);
  assert_int_equal(forbidden, 6);
  assert_int_equal(rc_system_restrict(&sys, keep), RC_OK);
  assert_int_equal(sys.configurations, 15);
  assert_int_equal(rc_system_standard(&sys), -1);
  /* G1 out of service on steps 2-4 (0-based), M2 on steps 5-6. */
  sys.maintenance[rc_system_find_unit(&sys, "G1")] = 0x1cu;
  sys.maintenance[rc_system_find_unit(&sys, "M2")] = 0x60u;
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  rc_mission_t mission;
  assert_int_equal(rc_mission_build(&mission, &sc.vessel, &sys, sc.speed_mps, sc.steps), RC_OK);
  const size_t n = 30;
  rc_powerchain_t *pc = rc_powerchain_create(&sys, n);
  assert_non_null(pc);
  fixture_set_t set, scratch;
  fixture_set(&set, &sys, n, 0);
  fixture_set(&scratch, &sys, n, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 3);
  assert_int_equal(rc_particles_sample_prior(&set.set, n, &sys, &rng), RC_OK);
  for (size_t t = 0; t < mission.steps; t++) {
    int chosen = -2;
    double risk = -1.0;
    assert_int_equal(
        rc_greedy_choose(pc, &set.set, &mission.demand[t], t, &scratch.set, &chosen, &risk),
        RC_OK);
    assert_true(chosen >= 0 && (size_t)chosen < sys.configurations);
    assert_true(rc_system_allowed(&sys, (size_t)chosen, t));
    const uint8_t gens = sys.configuration[chosen].subset[0];
    assert_true(gens != 0x3 && gens != 0x7);
    if (t >= 2 && t <= 4) {
      assert_false(rc_system_runs(&sys, (size_t)chosen, 0)); /* G1 */
    }
    if (t == 5 || t == 6) {
      assert_false(rc_system_runs(&sys, (size_t)chosen, 4)); /* M2 */
    }
    double want_risk;
    assert_int_equal(chosen, oracle(pc, &set.set, &mission.demand[t], t, &scratch.set,
                                    &want_risk));
    assert_true(risk == want_risk);
    assert_int_equal(rc_powerchain_transition(pc, &set.set, &set.set, (size_t)chosen,
                                              &mission.demand[t]),
                     RC_OK);
  }
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
  fixture_set_free(&scratch);
}

/* M1 has failed and G3 (60 kW) is worn out (P_max 22.5 kW): at P = 30 kW
 * (D = 41.3 kW) every configuration with M1 alone or with G3 alone is short
 * for every particle, the others for none. The greedy picks a risk-free
 * one: M2 running, not G3 alone. */
static void picks_the_least_risk_configuration_on_three_gensets(void **state) {
  (void)state;
  rc_system_t sys;
  fixture_three_gensets(&sys);
  const size_t n = 8;
  rc_powerchain_t *pc = rc_powerchain_create(&sys, n);
  assert_non_null(pc);
  fixture_set_t set, scratch;
  fixture_set(&set, &sys, n, 0);
  fixture_set(&scratch, &sys, n, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 21);
  assert_int_equal(rc_particles_sample_prior(&set.set, n, &sys, &rng), RC_OK);
  const size_t g3 = sys.unit[2].state_dim, m1 = sys.unit[3].state_dim;
  for (size_t i = 0; i < n; i++) {
    set.set.state[g3][i] = BOOST(sys.unit[2]).engine.max_leak_area_m2;
    set.set.state[m1][i] = 10.0 * ECC(sys.unit[3]).motor.failure_eccentricity;
  }
  const rc_demand_t demand = rc_chain_demand(&sys, 30.0);
  int chosen = -2;
  double risk = -1.0;
  assert_int_equal(rc_greedy_choose(pc, &set.set, &demand, 0, &scratch.set, &chosen, &risk),
                   RC_OK);
  char name[RC_CONFIGURATION_NAME_MAX];
  print_message("chosen %s\n", rc_system_configuration_name(&sys, (size_t)chosen, name,
                                                           sizeof name));
  assert_true(risk == 0.0);
  assert_true(rc_system_runs(&sys, (size_t)chosen, 4));    /* M2 */
  assert_true(sys.configuration[chosen].subset[0] != 0x4); /* not G3 alone */
  double want_risk;
  assert_int_equal(chosen, oracle(pc, &set.set, &demand, 0, &scratch.set, &want_risk));
  /* The configurations it passed over are as the design says. */
  for (size_t c = 0; c < sys.configurations; c++) {
    assert_int_equal(rc_powerchain_transition(pc, &set.set, &scratch.set, c, &demand), RC_OK);
    const double r = rc_powerchain_risk(&sys, &scratch.set, c, &demand);
    const int doomed =
        sys.configuration[c].subset[1] == 0x1 || sys.configuration[c].subset[0] == 0x4;
    assert_true(r == (doomed ? 1.0 : 0.0));
  }
  /* Forbid every risk-free configuration: then the least risk is 1 and the
   * rule takes the least added degradation among all that are left. */
  unsigned char keep[RC_MAX_CONFIGURATIONS];
  for (size_t c = 0; c < sys.configurations; c++) {
    keep[c] = (unsigned char)(sys.configuration[c].subset[1] == 0x1 ||
                              sys.configuration[c].subset[0] == 0x4);
  }
  assert_int_equal(rc_system_restrict(&sys, keep), RC_OK);
  rc_powerchain_t *restricted = rc_powerchain_create(&sys, n);
  assert_non_null(restricted);
  assert_int_equal(
      rc_greedy_choose(restricted, &set.set, &demand, 0, &scratch.set, &chosen, &risk), RC_OK);
  assert_true(risk == 1.0);
  assert_int_equal(chosen, oracle(restricted, &set.set, &demand, 0, &scratch.set, &want_risk));
  rc_powerchain_destroy(restricted);
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
  fixture_set_free(&scratch);
}

static void no_allowed_configuration_gives_minus_one_and_risk_one(void **state) {
  (void)state;
  rc_system_t sys;
  fixture_three_gensets(&sys);
  /* Both motors out of service on step 3: no configuration is allowed. */
  sys.maintenance[3] = sys.maintenance[4] = 1u << 3;
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  assert_int_equal(rc_system_allowed_list(&sys, 3, allowed), 0);
  assert_int_equal(rc_system_allowed_list(&sys, 2, allowed), 21);
  const size_t n = 5;
  rc_powerchain_t *pc = rc_powerchain_create(&sys, n);
  assert_non_null(pc);
  fixture_set_t set, scratch;
  fixture_set(&set, &sys, n, 0);
  fixture_set(&scratch, &sys, n, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 4);
  assert_int_equal(rc_particles_sample_prior(&set.set, n, &sys, &rng), RC_OK);
  const rc_demand_t demand = rc_chain_demand(&sys, 40.0);
  int chosen = 7;
  double risk = 0.5;
  assert_int_equal(rc_greedy_choose(pc, &set.set, &demand, 3, &scratch.set, &chosen, &risk),
                   RC_OK);
  assert_int_equal(chosen, -1);
  assert_true(risk == 1.0);
  chosen = 7;
  assert_int_equal(rc_greedy_choose(pc, &set.set, &demand, 3, &scratch.set, &chosen, NULL),
                   RC_OK);
  assert_int_equal(chosen, -1);
  /* The step before is unaffected. */
  assert_int_equal(rc_greedy_choose(pc, &set.set, &demand, 2, &scratch.set, &chosen, &risk),
                   RC_OK);
  assert_true(chosen >= 0);
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
  fixture_set_free(&scratch);
}

/* The tie-break measure: the sum over all units of the increase of the
 * weighted mean state over that unit's failure level. */
static void added_degradation_sums_every_unit_over_its_own_failure_level(void **state) {
  (void)state;
  rc_system_t sys;
  fixture_three_motors(&sys); /* E1 E2 M1 M2 M3 */
  BOOST(sys.unit[1]).engine.max_leak_area_m2 = 0.02;
  ECC(sys.unit[4]).motor.failure_eccentricity = 5.0;
  fixture_set_t before, after;
  fixture_set(&before, &sys, 2, 2);
  fixture_set(&after, &sys, 2, 2);
  before.set.weight[0] = after.set.weight[0] = 0.25;
  before.set.weight[1] = after.set.weight[1] = 0.75;
  const double b[5][2] = {{0.001, 0.002}, {0.0, 0.004}, {1e-3, 2e-3}, {1e-5, 1e-5}, {1.0, 2.0}};
  const double a[5][2] = {{0.003, 0.002}, {0.002, 0.008}, {1e-3, 4e-3}, {1e-5, 1e-5}, {2.0, 4.0}};
  double want = 0.0;
  const double scale[5] = {0.01, 0.02, 10.0, 10.0, 5.0};
  for (size_t d = 0; d < 5; d++) {
    for (size_t i = 0; i < 2; i++) {
      before.set.state[d][i] = b[d][i];
      after.set.state[d][i] = a[d][i];
    }
    const double mean_b = 0.25 * b[d][0] + 0.75 * b[d][1];
    const double mean_a = 0.25 * a[d][0] + 0.75 * a[d][1];
    want += (mean_a - mean_b) / scale[d];
  }
  /* 0.05 + 0.175 + 0.00015 + 0 + 0.35 */
  assert_close(rc_greedy_added_degradation(&sys, &before.set, &after.set), want, 1e-14, 0.0);
  assert_close(want, 0.05 + 0.175 + 0.00015 + 0.35, 1e-12, 0.0);
  assert_true(rc_greedy_added_degradation(&sys, &before.set, &before.set) == 0.0);
  fixture_set_free(&before);
  fixture_set_free(&after);
}

/* On a system with reconfiguration constraints (one switch a mission),
 * the choice among what a history admits: after the one switch only the
 * configuration applied stays admitted; without a history (or through
 * rc_greedy_choose) nothing is restricted and the unconstrained choice,
 * E1/M2 on the reference's first step (golden[0]), comes back. */
static void without_a_history_the_constraints_restrict_nothing(void **state) {
  (void)state;
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  sc.system.max_switches = 1;
  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&sc, &mission), RC_OK);
  const size_t n = 40;
  rc_powerchain_t *pc = rc_powerchain_create(&sc.system, n);
  assert_non_null(rc_powerchain_constraints(pc));
  fixture_set_t set, scratch;
  fixture_set(&set, &sc.system, n, 0);
  fixture_set(&scratch, &sc.system, n, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 11);
  assert_int_equal(rc_particles_sample_prior(&set.set, n, &sc.system, &rng), RC_OK);
  const int standard = rc_system_standard(&sc.system);
  rc_history_t used_up;
  rc_history_start(&used_up, standard);
  used_up.switches = 1;
  int chosen = -2;
  assert_int_equal(rc_greedy_choose_admitted(pc, &set.set, &mission.demand[0], 0, &used_up,
                                             &scratch.set, &chosen, NULL),
                   RC_OK);
  assert_int_equal(chosen, standard);
  assert_int_equal(rc_greedy_choose_admitted(pc, &set.set, &mission.demand[0], 0, NULL,
                                             &scratch.set, &chosen, NULL),
                   RC_OK);
  assert_int_equal(chosen, golden[0].config);
  assert_int_equal(
      rc_greedy_choose(pc, &set.set, &mission.demand[0], 0, &scratch.set, &chosen, NULL), RC_OK);
  assert_int_equal(chosen, golden[0].config);
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
  fixture_set_free(&scratch);
}

static void bad_arguments_are_refused(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  rc_powerchain_t *pc = rc_powerchain_create(&sys, 2);
  assert_non_null(pc);
  fixture_set_t set, scratch;
  fixture_set(&set, &sys, 2, 2);
  fixture_set(&scratch, &sys, 2, 0);
  const rc_demand_t demand = rc_chain_demand(&sys, 40.0);
  int chosen;
  double risk;
  assert_int_equal(rc_greedy_choose(NULL, &set.set, &demand, 0, &scratch.set, &chosen, &risk),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_greedy_choose(pc, NULL, &demand, 0, &scratch.set, &chosen, &risk),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_greedy_choose(pc, &set.set, NULL, 0, &scratch.set, &chosen, &risk),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_greedy_choose(pc, &set.set, &demand, 0, NULL, &chosen, &risk),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_greedy_choose(pc, &set.set, &demand, 0, &scratch.set, NULL, &risk),
                   RC_E_INVALID_ARG);
  /* A set of another size than the workspace's: the transition's error. */
  set.set.count = 1;
  assert_int_equal(rc_greedy_choose(pc, &set.set, &demand, 0, &scratch.set, &chosen, &risk),
                   RC_E_SIZE_MISMATCH);
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
  fixture_set_free(&scratch);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(reference_choices_are_todays_bit_for_bit),
      cmocka_unit_test(never_picks_a_configuration_the_step_does_not_allow),
      cmocka_unit_test(picks_the_least_risk_configuration_on_three_gensets),
      cmocka_unit_test(no_allowed_configuration_gives_minus_one_and_risk_one),
      cmocka_unit_test(added_degradation_sums_every_unit_over_its_own_failure_level),
      cmocka_unit_test(without_a_history_the_constraints_restrict_nothing),
      cmocka_unit_test(bad_arguments_are_refused),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
