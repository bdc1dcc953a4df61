/* Messages module: every validation rule of incoming mission and health
 * messages rejects with a message naming the field and leaves what was
 * accepted before untouched; good messages are converted exactly. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "reconf/messages.h"
#include "reconf/reconf.h"

#define N 4
#define CAPACITY 8

typedef struct {
  rc_scenario_t scenario;
  rc_mission_state_t mission;
  double speeds[16];
  double arrays[11][N];
  reconf_health_estimate_t msg;
  void *mem;
  rc_particles_t out;
  char why[200];
} fixture_t;

static reconf_mission_t mission_msg(fixture_t *f, const char *id, int total, int first) {
  return (reconf_mission_t){.timestamp_us = 1, .mission_id = (char *)(uintptr_t)id,
                            .total_steps = total, .first_step = first,
                            .speed_count = total - first, .speed_mps = f->speeds};
}

static rc_status_t apply(fixture_t *f, reconf_mission_t m) {
  return rc_message_mission_apply(&f->mission, &m, &f->scenario.vessel,
                                  &f->scenario.propulsion, f->why, sizeof f->why);
}

static int setup(void **state) {
  fixture_t *f = calloc(1, sizeof *f);
  assert_non_null(f);
  rc_scenario_default(&f->scenario);
  memcpy(f->speeds, f->scenario.speed_mps, 16 * sizeof(double));
  assert_int_equal(apply(f, mission_msg(f, "m1", 16, 0)), RC_OK);
  for (int a = 0; a < 11; a++) {
    for (int i = 0; i < N; i++) {
      f->arrays[a][i] = 1e-3 * (a + 1) + 1e-5 * i;
    }
  }
  reconf_health_estimate_t *m = &f->msg;
  m->mission_id = "m1";
  m->step = 3;
  m->sequence = 10;
  m->particle_count = N;
  double **fields[10] = {&m->leak_area_1_m2, &m->leak_area_2_m2, &m->eccentricity_1,
                         &m->eccentricity_2, &m->c_p_1,          &m->c_n_1,
                         &m->c_p_2,          &m->c_n_2,          &m->alpha_1,
                         &m->alpha_2};
  for (int a = 0; a < 10; a++) {
    *fields[a] = f->arrays[a];
  }
  f->mem = malloc(rc_particles_bytes(CAPACITY));
  assert_int_equal(rc_particles_init(&f->out, CAPACITY, f->mem, rc_particles_bytes(CAPACITY)),
                   RC_OK);
  *state = f;
  return 0;
}

static int teardown(void **state) {
  fixture_t *f = *state;
  free(f->mem);
  free(f);
  return 0;
}

static void new_mission_is_converted_with_the_vessel_model(void **state) {
  fixture_t *f = *state;
  rc_mission_t expected;
  assert_int_equal(rc_scenario_mission(&f->scenario, &expected), RC_OK);
  assert_true(f->mission.known);
  assert_string_equal(f->mission.id, "m1");
  assert_int_equal(f->mission.mission.steps, 16);
  for (size_t t = 0; t < 16; t++) {
    assert_true(f->mission.mission.demand[t].motor_power_kw == expected.demand[t].motor_power_kw);
  }
}

static void update_replaces_speeds_from_first_step(void **state) {
  fixture_t *f = *state;
  const double before = f->mission.mission.demand[9].motor_power_kw;
  double later[6] = {6.1, 6.1, 6.1, 6.1, 6.1, 6.1};
  reconf_mission_t m = mission_msg(f, "m1", 16, 10);
  m.speed_mps = later;
  assert_int_equal(apply(f, m), RC_OK);
  assert_true(f->mission.mission.demand[9].motor_power_kw == before);
  assert_true(f->mission.mission.speed_mps[10] == 6.1);
  assert_true(f->mission.mission.demand[10].motor_power_kw > 60.0);
}

/* Each bad mission message, and the known mission is untouched. */
static void bad_missions_are_rejected_and_change_nothing(void **state) {
  fixture_t *f = *state;
  const rc_mission_state_t before = f->mission;
  struct {
    reconf_mission_t msg;
    const char *needle;
  } cases[8];
  cases[0].msg = mission_msg(f, "", 16, 0), cases[0].needle = "mission_id";
  cases[1].msg = mission_msg(f, "m2", 0, 0), cases[1].needle = "total_steps";
  cases[2].msg = mission_msg(f, "m2", 65, 0), cases[2].needle = "total_steps";
  cases[3].msg = mission_msg(f, "m2", 16, 3), cases[3].needle = "first_step";
  cases[4].msg = mission_msg(f, "m1", 12, 0), cases[4].needle = "total_steps";
  cases[5].msg = mission_msg(f, "m1", 16, 16), cases[5].needle = "first_step";
  cases[6].msg = mission_msg(f, "m2", 16, 0), cases[6].msg.speed_count = 15,
  cases[6].needle = "speed_count";
  double bad_speeds[16];
  memcpy(bad_speeds, f->speeds, sizeof bad_speeds);
  bad_speeds[4] = NAN;
  cases[7].msg = mission_msg(f, "m2", 16, 0), cases[7].msg.speed_mps = bad_speeds,
  cases[7].needle = "speed_mps[4]";
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    f->why[0] = '\0';
    assert_int_equal(apply(f, cases[c].msg), RC_E_INVALID_ARG);
    assert_non_null(strstr(f->why, cases[c].needle));
    assert_memory_equal(&f->mission, &before, sizeof before);
  }
  bad_speeds[4] = -1.0;
  reconf_mission_t negative = mission_msg(f, "m2", 16, 0);
  negative.speed_mps = bad_speeds;
  assert_int_equal(apply(f, negative), RC_E_INVALID_ARG);
  assert_memory_equal(&f->mission, &before, sizeof before);
}

static rc_status_t read_health(fixture_t *f, int64_t last_sequence) {
  return rc_message_health_read(&f->msg, &f->mission, last_sequence, &f->out, f->why,
                                sizeof f->why);
}

static void good_estimate_is_copied_exactly(void **state) {
  fixture_t *f = *state;
  assert_int_equal(read_health(f, 9), RC_OK);
  assert_int_equal(f->out.count, N);
  for (int i = 0; i < N; i++) {
    assert_true(f->out.state[RC_L1][i] == f->arrays[0][i]);
    assert_true(f->out.state[RC_E2][i] == f->arrays[3][i]);
    assert_true(f->out.param[RC_CP1][i] == f->arrays[4][i]);
    assert_true(f->out.param[RC_ALPHA2][i] == f->arrays[9][i]);
    assert_true(f->out.weight[i] == 1.0 / N);
  }
  /* weights are normalised */
  double w[N] = {1.0, 1.0, 2.0, 4.0};
  f->msg.weight_count = N;
  f->msg.weights = w;
  f->msg.sequence = 11;
  assert_int_equal(read_health(f, 10), RC_OK);
  assert_true(fabs(f->out.weight[3] - 0.5) < 1e-15);
  assert_true(fabs(f->out.weight[0] - 0.125) < 1e-15);
}

/* Each rule, one bad field at a time; `out` keeps the last good estimate. */
static void bad_estimates_are_rejected_and_change_nothing(void **state) {
  fixture_t *f = *state;
  assert_int_equal(read_health(f, 9), RC_OK);
  const double kept = f->out.state[RC_L1][0];
  const size_t kept_count = f->out.count;
  const reconf_health_estimate_t good = f->msg;
  double w_bad[N] = {1.0, -1.0, 1.0, 1.0};
  double w_zero[N] = {0.0, 0.0, 0.0, 0.0};
  rc_mission_state_t unknown = {0};
  for (int c = 0; c < 13; c++) {
    f->msg = good;
    double saved = 0.0;
    const rc_mission_state_t *mission = &f->mission;
    int64_t last = 9;
    const char *needle = NULL;
    switch (c) {
    case 0: mission = &unknown, needle = "no mission"; break;
    case 1: f->msg.mission_id = "other", needle = "mission_id"; break;
    case 2: f->msg.step = 16, needle = "step"; break;
    case 3: f->msg.step = -1, needle = "step"; break;
    case 4: last = 10, needle = "sequence"; break;
    case 5: f->msg.particle_count = CAPACITY + 1, needle = "particle_count"; break;
    case 6: f->msg.particle_count = 0, needle = "particle_count"; break;
    case 7: f->msg.c_n_2 = NULL, needle = "c_n_2: missing"; break;
    case 8: saved = f->arrays[2][1], f->arrays[2][1] = NAN, needle = "eccentricity_1[1]"; break;
    case 9: saved = f->arrays[1][2], f->arrays[1][2] = -1e-4, needle = "leak_area_2_m2[2]"; break;
    case 10: saved = f->arrays[8][0], f->arrays[8][0] = INFINITY, needle = "alpha_1[0]"; break;
    case 11: f->msg.weight_count = N, f->msg.weights = w_bad, needle = "weights[1]"; break;
    default: f->msg.weight_count = N, f->msg.weights = w_zero, needle = "sum"; break;
    }
    f->why[0] = '\0';
    assert_int_equal(rc_message_health_read(&f->msg, mission, last, &f->out, f->why,
                                            sizeof f->why),
                     RC_E_INVALID_ARG);
    assert_non_null(strstr(f->why, needle));
    assert_true(f->out.state[RC_L1][0] == kept);
    assert_int_equal(f->out.count, kept_count);
    if (c == 8) f->arrays[2][1] = saved;
    if (c == 9) f->arrays[1][2] = saved;
    if (c == 10) f->arrays[8][0] = saved;
  }
  f->msg = good;
  f->msg.weight_count = 2;
  assert_int_equal(read_health(f, 9), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "weight_count"));
}

static void decision_carries_the_plan_or_the_fallback(void **state) {
  (void)state;
  static rc_plan_t plan;
  memset(&plan, 0, sizeof plan);
  plan.steps = 3;
  plan.chosen = rc_configuration_at(2);
  for (int k = 0; k < 3; k++) {
    plan.plan[k] = rc_configuration_at(2 + k);
    plan.predicted_risk[k] = 0.1 * k;
  }
  plan.stats.iterations = 500;
  plan.stats.seconds = 0.25;
  reconf_decision_t d;
  rc_decision_storage_t storage;
  rc_message_decision_fill(&d, &storage, &plan, rc_configuration_standard(), "m1", 13, 42, 7,
                           0, "planned");
  assert_int_equal(d.engines, (int)plan.chosen.engines);
  assert_int_equal(d.motors, (int)plan.chosen.motors);
  assert_int_equal(d.plan_steps, 3);
  for (int k = 0; k < 3; k++) {
    assert_int_equal(d.plan_engines[k], (int)plan.plan[k].engines);
    assert_int_equal(d.plan_motors[k], (int)plan.plan[k].motors);
    assert_true(d.plan_risk[k] == plan.predicted_risk[k]);
  }
  assert_true(d.iterations == 500 && d.decision_s == 0.25 && d.health_sequence == 42);
  assert_string_equal(d.status_text, "planned");

  rc_message_decision_fill(&d, &storage, NULL, rc_configuration_standard(), "m1", 13, 42, 7, 3,
                           "fallback");
  assert_int_equal(d.engines, RC_UNITS_BOTH);
  assert_int_equal(d.motors, RC_UNITS_BOTH);
  assert_int_equal(d.plan_steps, 1);
  assert_true(d.predicted_risk < 0.0);
  assert_int_equal(d.status_code, 3);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(new_mission_is_converted_with_the_vessel_model, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(update_replaces_speeds_from_first_step, setup, teardown),
      cmocka_unit_test_setup_teardown(bad_missions_are_rejected_and_change_nothing, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(good_estimate_is_copied_exactly, setup, teardown),
      cmocka_unit_test_setup_teardown(bad_estimates_are_rejected_and_change_nothing, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(decision_carries_the_plan_or_the_fallback, setup,
                                      teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
