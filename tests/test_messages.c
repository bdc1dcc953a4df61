/* Messages module: every validation rule of incoming mission and health
 * messages rejects with a message naming the field and leaves what was
 * accepted before untouched; good messages are converted exactly, for the
 * reference vessel and for a system of other dimensions (three gensets); an
 * estimate for another system is refused saying so; raw estimate bytes are
 * checked before lcm-gen decodes them; decisions carry the configuration's
 * index, name and units and are checked against the system on reading. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "reconf/messages.h"
#include "reconf/reconf.h"
#include "system_fixture.h"

#define N 4
#define CAPACITY 8

/* Three gensets G1, G2 (108 kW), G3 (60 kW) and motors M1, M2
 * (tests/system_fixture.h): 5 states, 8 parameters, 21 configurations. */
static void three_gensets(rc_system_t *sys) {
  fixture_three_gensets(sys);
  assert_int_equal(sys->state_dim, 5);
  assert_int_equal(sys->param_dim, 8);
  assert_int_equal(sys->configurations, 21);
}

typedef struct {
  rc_scenario_t scenario;
  rc_mission_state_t mission;
  double speeds[16];
  double states[4][N];
  double params[6][N];
  double *state_rows[4];
  double *param_rows[6];
  reconf_health_estimate_t msg;
  void *mem;
  rc_particles_t out;
  char why[256];
} fixture_t;

static reconf_mission_t mission_msg(fixture_t *f, const char *id, int total, int first) {
  return (reconf_mission_t){.timestamp_us = 1, .mission_id = (char *)(uintptr_t)id,
                            .total_steps = total, .first_step = first,
                            .speed_count = total - first, .speed_mps = f->speeds};
}

static rc_status_t apply(fixture_t *f, reconf_mission_t m) {
  return rc_message_mission_apply(&f->mission, &m, &f->scenario.vessel, &f->scenario.system,
                                  f->why, sizeof f->why);
}

static int setup(void **state) {
  fixture_t *f = calloc(1, sizeof *f);
  assert_non_null(f);
  rc_scenario_default(&f->scenario);
  memcpy(f->speeds, f->scenario.speed_mps, 16 * sizeof(double));
  assert_int_equal(apply(f, mission_msg(f, "m1", 16, 0)), RC_OK);
  for (int d = 0; d < 4; d++) {
    for (int i = 0; i < N; i++) {
      f->states[d][i] = 1e-3 * (d + 1) + 1e-5 * i;
    }
    f->state_rows[d] = f->states[d];
  }
  for (int d = 0; d < 6; d++) {
    for (int i = 0; i < N; i++) {
      f->params[d][i] = 1e-2 * (d + 1) + 1e-5 * i;
    }
    f->param_rows[d] = f->params[d];
  }
  reconf_health_estimate_t *m = &f->msg;
  m->mission_id = "m1";
  m->step = 3;
  m->sequence = 10;
  m->system_fingerprint = (int64_t)rc_system_fingerprint(&f->scenario.system);
  m->particle_count = N;
  m->state_dim = 4;
  m->param_dim = 6;
  m->states = f->state_rows;
  m->params = f->param_rows;
  const rc_system_t *sys = &f->scenario.system;
  f->mem = malloc(rc_particles_bytes(sys, CAPACITY));
  assert_int_equal(
      rc_particles_init(&f->out, sys, CAPACITY, f->mem, rc_particles_bytes(sys, CAPACITY)),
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
    assert_true(f->mission.mission.demand[t].stage[0] == expected.demand[t].stage[0]);
    assert_true(f->mission.mission.demand[t].stage[1] ==
                expected.demand[t].stage[1]);
  }
}

static void update_replaces_speeds_from_first_step(void **state) {
  fixture_t *f = *state;
  const double before = f->mission.mission.demand[9].stage[0];
  double later[6] = {6.1, 6.1, 6.1, 6.1, 6.1, 6.1};
  reconf_mission_t m = mission_msg(f, "m1", 16, 10);
  m.speed_mps = later;
  assert_int_equal(apply(f, m), RC_OK);
  assert_true(f->mission.mission.demand[9].stage[0] == before);
  assert_true(f->mission.mission.speed_mps[10] == 6.1);
  assert_true(f->mission.mission.demand[10].stage[0] > 60.0);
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
  /* an absurd speed is an input error, not a mission to plan */
  bad_speeds[4] = 1e6;
  assert_int_equal(apply(f, negative), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "0 to 50 m/s"));
  bad_speeds[4] = RC_MAX_SPEED_MPS + 1e-9;
  assert_int_equal(apply(f, negative), RC_E_INVALID_ARG);
  assert_memory_equal(&f->mission, &before, sizeof before);
  bad_speeds[4] = 7.0; /* fast, but a speed */
  assert_int_equal(apply(f, negative), RC_OK);
}

/* Uncertain demand: standard deviations per speed, kept by an update for
 * the steps before it, and bad ones rejected. */
static void missions_carry_speed_standard_deviations(void **state) {
  fixture_t *f = *state;
  double sd[16];
  for (int t = 0; t < 16; t++) {
    sd[t] = 0.05 * f->speeds[t];
  }
  reconf_mission_t m = mission_msg(f, "u1", 16, 0);
  m.speed_sd_count = 16;
  m.speed_sd_mps = sd;
  assert_int_equal(apply(f, m), RC_OK);
  assert_true(rc_mission_uncertain(&f->mission.mission, 0));
  assert_true(f->mission.mission.speed_sd_mps[3] == sd[3]);
  /* an update without sd: its steps become known, the earlier keep theirs */
  reconf_mission_t update = mission_msg(f, "u1", 16, 10);
  assert_int_equal(apply(f, update), RC_OK);
  assert_true(f->mission.mission.speed_sd_mps[9] == sd[9]);
  assert_true(f->mission.mission.speed_sd_mps[10] == 0.0);
  assert_false(rc_mission_uncertain(&f->mission.mission, 10));
  const rc_mission_state_t before = f->mission;
  m.speed_sd_count = 15;
  assert_int_equal(apply(f, m), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "speed_sd_count 15"));
  m.speed_sd_count = 16;
  const double bad[] = {-0.1, NAN, INFINITY, RC_MAX_SPEED_MPS + 1.0};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    sd[7] = bad[k];
    assert_int_equal(apply(f, m), RC_E_INVALID_ARG);
    assert_non_null(strstr(f->why, "speed_sd_mps[7]"));
    assert_memory_equal(&f->mission, &before, sizeof before);
  }
}

/* Sea states: the message's set is the mission's; an update without them
 * clears them; bad counts and values are refused and change nothing. */
static void missions_carry_sea_states(void **state) {
  fixture_t *f = *state;
  double w[RC_MAX_SEA_STATES + 1] = {3.0, 1.0}, fac[RC_MAX_SEA_STATES + 1] = {1.0, 1.2};
  reconf_mission_t m = mission_msg(f, "s1", 16, 0);
  m.sea_state_count = 2;
  m.sea_state_weight = w;
  m.sea_state_speed_factor = fac;
  assert_int_equal(apply(f, m), RC_OK);
  const rc_mission_t *got = &f->mission.mission;
  assert_int_equal(got->sea_states, 2);
  assert_true(got->sea_factor[1] == 1.2 && got->sea_cdf[0] == 0.75 && got->sea_cdf[1] == 1.0);
  assert_true(rc_mission_step_uncertain(got, 15));
  assert_true(got->demand_bound[0].stage[0] > got->demand[0].stage[0]);
  reconf_mission_t update = mission_msg(f, "s1", 16, 10);
  assert_int_equal(apply(f, update), RC_OK);
  assert_int_equal(f->mission.mission.sea_states, 0);
  assert_false(rc_mission_uncertain(&f->mission.mission, 0));
  assert_int_equal(apply(f, m), RC_OK);
  const rc_mission_state_t before = f->mission;
  const struct {
    int count;
    int at;
    double weight, factor;
    const char *needle;
  } bad[] = {
      {-1, 0, 1.0, 1.0, "sea_state_count -1 outside 0..8"},
      {RC_MAX_SEA_STATES + 1, 0, 1.0, 1.0, "sea_state_count 9 outside 0..8"},
      {2, 1, 0.0, 1.0, "sea_state_weight[1]"},
      {2, 1, -1.0, 1.0, "sea_state_weight[1]"},
      {2, 1, NAN, 1.0, "sea_state_weight[1]"},
      {2, 1, INFINITY, 1.0, "sea_state_weight[1]"},
      {2, 1, RC_SEA_WEIGHT_MAX * 2, 1.0, "sea_state_weight[1]"},
      {2, 0, 1.0, 0.0, "sea_state_speed_factor[0]"},
      {2, 0, 1.0, NAN, "sea_state_speed_factor[0]"},
      {2, 0, 1.0, RC_SEA_FACTOR_MAX + 0.01, "sea_state_speed_factor[0] = 3.01"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    for (int j = 0; j <= RC_MAX_SEA_STATES; j++) {
      w[j] = 1.0;
      fac[j] = 1.0;
    }
    w[bad[k].at] = bad[k].weight;
    fac[bad[k].at] = bad[k].factor;
    m.sea_state_count = bad[k].count;
    assert_int_equal(apply(f, m), RC_E_INVALID_ARG);
    if (strstr(f->why, bad[k].needle) == NULL) {
      fail_msg("case %zu: '%s' does not say '%s'", k, f->why, bad[k].needle);
    }
    assert_memory_equal(&f->mission, &before, sizeof before);
  }
}

static rc_status_t read_health(fixture_t *f, int64_t last_sequence) {
  return rc_message_health_read(&f->msg, &f->mission, &f->scenario.system, last_sequence,
                                &f->out, f->why, sizeof f->why);
}

static void good_estimate_is_copied_exactly(void **state) {
  fixture_t *f = *state;
  assert_int_equal(read_health(f, 9), RC_OK);
  assert_int_equal(f->out.count, N);
  for (int i = 0; i < N; i++) {
    for (int d = 0; d < 4; d++) {
      assert_true(f->out.state[d][i] == f->states[d][i]);
    }
    for (int d = 0; d < 6; d++) {
      assert_true(f->out.param[d][i] == f->params[d][i]);
    }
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

/* Each rule, one bad field at a time; `out` keeps the last good estimate.
 * Bad values are named by array, dimension, particle and unit. */
static void bad_estimates_are_rejected_and_change_nothing(void **state) {
  fixture_t *f = *state;
  assert_int_equal(read_health(f, 9), RC_OK);
  const double kept = f->out.state[0][0];
  const size_t kept_count = f->out.count;
  const reconf_health_estimate_t good = f->msg;
  double w_bad[N] = {1.0, -1.0, 1.0, 1.0};
  double w_zero[N] = {0.0, 0.0, 0.0, 0.0};
  double *missing_row[6];
  memcpy(missing_row, f->param_rows, sizeof missing_row);
  missing_row[3] = NULL;
  rc_mission_state_t unknown = {0};
  for (int c = 0; c < 15; c++) {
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
    case 7: f->msg.params = missing_row, needle = "params[3] (E2 c_n): missing"; break;
    case 8:
      saved = f->states[2][1], f->states[2][1] = NAN;
      needle = "states[2][1] (M1 eccentricity): NaN";
      break;
    case 9:
      saved = f->states[1][2], f->states[1][2] = -1e-4;
      needle = "states[1][2] (E2 leak_area_m2) = -0.0001";
      break;
    case 10:
      saved = f->params[4][0], f->params[4][0] = INFINITY;
      needle = "params[4][0] (M1 alpha)";
      break;
    case 11: f->msg.weight_count = N, f->msg.weights = w_bad, needle = "weights[1]"; break;
    case 12: f->msg.weight_count = N, f->msg.weights = w_zero, needle = "sum"; break;
    case 13: f->msg.states = NULL, needle = "states: missing"; break;
    default: f->msg.weight_count = 2, needle = "weight_count"; break;
    }
    f->why[0] = '\0';
    assert_int_equal(rc_message_health_read(&f->msg, mission, &f->scenario.system, last, &f->out,
                                            f->why, sizeof f->why),
                     RC_E_INVALID_ARG);
    if (strstr(f->why, needle) == NULL) {
      fail_msg("case %d: '%s' does not say '%s'", c, f->why, needle);
    }
    assert_true(f->out.state[0][0] == kept);
    assert_int_equal(f->out.count, kept_count);
    if (c == 8) f->states[2][1] = saved;
    if (c == 9) f->states[1][2] = saved;
    if (c == 10) f->params[4][0] = saved;
  }
}

/* An estimate made for another system is refused with the reason, whether
 * its dimensions differ (three gensets) or only a parameter does. */
static void estimate_for_another_system_is_rejected_with_the_reason(void **state) {
  fixture_t *f = *state;
  assert_int_equal(read_health(f, 9), RC_OK);
  const double kept = f->out.state[0][0];
  const reconf_health_estimate_t good = f->msg;
  const uint64_t ours = rc_system_fingerprint(&f->scenario.system);

  rc_system_t other;
  three_gensets(&other);
  const uint64_t theirs = rc_system_fingerprint(&other);
  assert_true(theirs != ours);
  char expected[64];

  /* another system's fingerprint and dims */
  f->msg = good;
  f->msg.system_fingerprint = (int64_t)theirs;
  f->msg.state_dim = 5;
  f->msg.param_dim = 8;
  assert_int_equal(read_health(f, 9), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "another system"));
  snprintf(expected, sizeof expected, "%016llx", (unsigned long long)theirs);
  assert_non_null(strstr(f->why, expected));
  snprintf(expected, sizeof expected, "%016llx", (unsigned long long)ours);
  assert_non_null(strstr(f->why, expected));
  assert_non_null(strstr(f->why, "state_dim 5, param_dim 8 where the system has 4, 6"));

  /* our fingerprint, other dims: a sender's bug, still named */
  f->msg = good;
  f->msg.state_dim = 5;
  assert_int_equal(read_health(f, 9), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "state_dim 5, param_dim 6 where the system has 4, 6"));
  f->msg = good;
  f->msg.param_dim = 5;
  assert_int_equal(read_health(f, 9), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "param_dim 5"));

  /* same dims, one parameter changed: still another system */
  rc_system_t tweaked = f->scenario.system;
  BOOST(tweaked.unit[1]).engine.rated_power_kw = 60.0;
  f->msg = good;
  f->msg.system_fingerprint = (int64_t)rc_system_fingerprint(&tweaked);
  assert_true((uint64_t)f->msg.system_fingerprint != ours);
  assert_int_equal(read_health(f, 9), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "another system"));
  assert_null(strstr(f->why, "state_dim"));

  assert_true(f->out.state[0][0] == kept);
  assert_int_equal(f->out.count, N);

  /* `out` laid out for another system is a caller's error */
  void *mem = malloc(rc_particles_bytes(&other, CAPACITY));
  rc_particles_t wrong;
  assert_int_equal(rc_particles_init(&wrong, &other, CAPACITY, mem,
                                     rc_particles_bytes(&other, CAPACITY)),
                   RC_OK);
  f->msg = good;
  assert_int_equal(rc_message_health_read(&f->msg, &f->mission, &f->scenario.system, 9, &wrong,
                                          f->why, sizeof f->why),
                   RC_E_SIZE_MISMATCH);
  free(mem);
}

/* Fill a set of `sys`'s dims with distinct values. */
static void distinct_particles(rc_particles_t *set, size_t n) {
  set->count = n;
  for (size_t i = 0; i < n; i++) {
    for (size_t d = 0; d < set->state_dim; d++) {
      set->state[d][i] = 1e-4 * (double)(d + 1) + 1e-7 * (double)i;
    }
    for (size_t d = 0; d < set->param_dim; d++) {
      set->param[d][i] = 1e-2 * (double)(d + 1) + 1e-6 * (double)i;
    }
  }
  rc_particles_set_uniform_weights(set);
}

/* A three-genset estimate: filled from a set, encoded, checked and decoded
 * from the raw bytes, read back exactly; a reference estimate is refused. */
static void three_genset_estimate_round_trips(void **state) {
  fixture_t *f = *state;
  rc_system_t sys;
  three_gensets(&sys);
  const size_t bytes = rc_particles_bytes(&sys, CAPACITY);
  void *src_mem = malloc(bytes), *dst_mem = malloc(bytes);
  rc_particles_t src, dst;
  assert_int_equal(rc_particles_init(&src, &sys, CAPACITY, src_mem, bytes), RC_OK);
  assert_int_equal(rc_particles_init(&dst, &sys, CAPACITY, dst_mem, bytes), RC_OK);
  distinct_particles(&src, N);

  rc_mission_state_t mission = {0};
  reconf_mission_t m = mission_msg(f, "g3", 16, 0);
  assert_int_equal(rc_message_mission_apply(&mission, &m, &f->scenario.vessel, &sys, f->why,
                                            sizeof f->why),
                   RC_OK);

  reconf_health_estimate_t msg;
  assert_int_equal(rc_message_health_fill(&msg, &sys, &src, "g3", 5, 2, 77), RC_OK);
  assert_int_equal(msg.state_dim, 5);
  assert_int_equal(msg.param_dim, 8);
  assert_int_equal(msg.weight_count, 0); /* equal weights are not sent */
  assert_true((uint64_t)msg.system_fingerprint == rc_system_fingerprint(&sys));
  const int size = reconf_health_estimate_t_encoded_size(&msg);
  unsigned char *buf = malloc((size_t)size);
  assert_int_equal(reconf_health_estimate_t_encode(buf, 0, size, &msg), size);

  reconf_health_estimate_t back;
  assert_int_equal(rc_message_health_decode(buf, (size_t)size, CAPACITY, &back, f->why,
                                            sizeof f->why),
                   RC_OK);
  assert_int_equal(rc_message_health_read(&back, &mission, &sys, 4, &dst, f->why, sizeof f->why),
                   RC_OK);
  assert_int_equal(dst.count, N);
  for (size_t i = 0; i < N; i++) {
    for (size_t d = 0; d < 5; d++) {
      assert_true(dst.state[d][i] == src.state[d][i]);
    }
    for (size_t d = 0; d < 8; d++) {
      assert_true(dst.param[d][i] == src.param[d][i]);
    }
  }
  /* the unit names follow the new layout: G3 is state 2, M1 state 3 */
  src.state[3][1] = NAN;
  assert_int_equal(rc_message_health_read(&msg, &mission, &sys, 4, &dst, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "states[3][1] (M1 eccentricity): NaN"));
  src.state[2][0] = -1.0;
  src.state[3][1] = 0.0;
  assert_int_equal(rc_message_health_read(&msg, &mission, &sys, 4, &dst, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "states[2][0] (G3 leak_area_m2)"));
  assert_true(dst.state[2][0] != -1.0);
  reconf_health_estimate_t_decode_cleanup(&back);

  /* the reference estimate is for another system here */
  f->msg.mission_id = "g3";
  assert_int_equal(rc_message_health_read(&f->msg, &mission, &sys, 4, &dst, f->why,
                                          sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "another system"));
  assert_non_null(strstr(f->why, "state_dim 4, param_dim 6 where the system has 5, 8"));

  /* a set of other dims cannot be sent as this system's */
  assert_int_equal(rc_message_health_fill(&msg, &sys, &f->out, "g3", 6, 2, 77),
                   RC_E_SIZE_MISMATCH);
  /* unequal weights are sent */
  src.weight[0] *= 2.0;
  assert_int_equal(rc_message_health_fill(&msg, &sys, &src, "g3", 6, 2, 77), RC_OK);
  assert_int_equal(msg.weight_count, N);
  free(buf);
  free(src_mem);
  free(dst_mem);
}

/* Raw bytes: every structural fault is refused before lcm-gen decodes. */
static void raw_estimate_bytes_are_checked_before_decoding(void **state) {
  fixture_t *f = *state;
  f->msg.weight_count = 0;
  const int size = reconf_health_estimate_t_encoded_size(&f->msg);
  unsigned char *buf = malloc((size_t)size + 16);
  assert_int_equal(reconf_health_estimate_t_encode(buf, 0, size, &f->msg), size);
  reconf_health_estimate_t back;
  assert_int_equal(rc_message_health_decode(buf, (size_t)size, CAPACITY, &back, f->why,
                                            sizeof f->why),
                   RC_OK);
  assert_int_equal(back.state_dim, 4);
  assert_true(back.states[3][2] == f->states[3][2]);
  assert_true(back.params[5][3] == f->params[5][3]);
  reconf_health_estimate_t_decode_cleanup(&back);

  /* every truncation (nothing to clean up, nothing leaks) */
  for (int cut = 0; cut < size; cut++) {
    f->why[0] = '\0';
    assert_int_equal(rc_message_health_decode(buf, (size_t)cut, CAPACITY, &back, f->why,
                                              sizeof f->why),
                     RC_E_INVALID_ARG);
    assert_true(f->why[0] != '\0');
    assert_null(back.states);
  }
  /* trailing bytes */
  memset(buf + size, 0, 16);
  assert_int_equal(rc_message_health_decode(buf, (size_t)size + 8, CAPACITY, &back, f->why,
                                            sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "trailing"));

  /* patched header fields: particle_count, state_dim, param_dim, id length */
  const size_t id_at = 8 + 16;
  const size_t count_at = id_at + 4 + strlen("m1") + 1 + 4 + 8;
  const struct {
    size_t at;
    uint32_t value;
    const char *needle;
  } patches[] = {
      {count_at, 0x7fffff00u, "particle_count 2147483392 outside 1..8"},
      {count_at, 0u, "particle_count 0"},
      {count_at, 0xffffffffu, "particle_count -1"},
      {count_at + 4, 33u, "state_dim 33 outside 0..32"},
      {count_at + 4, 0x80000000u, "state_dim -2147483648"},
      {count_at + 8, 33u, "param_dim 33 outside 0..32"},
      {count_at + 8, 7u, "truncated"},
      {id_at, 0x7fffffffu, "mission_id: length"},
      {id_at, 2u, "NUL"},
      {0, 0x12345678u, "not a reconf.health_estimate_t"},
  };
  for (size_t p = 0; p < sizeof patches / sizeof patches[0]; p++) {
    unsigned char *bad = malloc((size_t)size);
    memcpy(bad, buf, (size_t)size);
    for (int b = 0; b < 4; b++) {
      bad[patches[p].at + (size_t)b] = (unsigned char)(patches[p].value >> (24 - 8 * b));
    }
    f->why[0] = '\0';
    assert_int_equal(rc_message_health_decode(bad, (size_t)size, CAPACITY, &back, f->why,
                                              sizeof f->why),
                     RC_E_INVALID_ARG);
    if (strstr(f->why, patches[p].needle) == NULL) {
      fail_msg("patch %zu: '%s' does not say '%s'", p, f->why, patches[p].needle);
    }
    free(bad);
  }
  /* a weight_count that is neither 0 nor particle_count */
  double w[N] = {1, 1, 1, 1};
  f->msg.weight_count = N;
  f->msg.weights = w;
  const int wsize = reconf_health_estimate_t_encoded_size(&f->msg);
  unsigned char *wbuf = malloc((size_t)wsize);
  assert_int_equal(reconf_health_estimate_t_encode(wbuf, 0, wsize, &f->msg), wsize);
  assert_int_equal(rc_message_health_decode(wbuf, (size_t)wsize, CAPACITY, &back, f->why,
                                            sizeof f->why),
                   RC_OK);
  reconf_health_estimate_t_decode_cleanup(&back);
  wbuf[wsize - N * 8 - 1] = 3; /* weight_count 4 -> 3 */
  assert_int_equal(rc_message_health_decode(wbuf, (size_t)wsize, CAPACITY, &back, f->why,
                                            sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "weight_count 3"));
  free(wbuf);
  free(buf);
}

static void decision_carries_names_units_and_the_plan(void **state) {
  fixture_t *f = *state;
  rc_system_t sys;
  three_gensets(&sys);
  static rc_plan_t plan;
  memset(&plan, 0, sizeof plan);
  plan.steps = 3;
  int e3_m2 = -1;
  assert_int_equal(rc_system_configuration_parse(&sys, "G3/M2", &e3_m2), RC_OK);
  plan.chosen = e3_m2;
  for (int k = 0; k < 3; k++) {
    plan.plan[k] = k == 0 ? e3_m2 : 10 + k;
    plan.predicted_risk[k] = 0.1 * k;
  }
  plan.stats.iterations = 500;
  plan.stats.seconds = 0.25;
  reconf_decision_t d;
  rc_decision_storage_t storage;
  rc_message_decision_fill(&d, &storage, &sys, &plan, -1, "m1", 13, 42, 7, 0, "planned");
  assert_int_equal(d.configuration, e3_m2);
  assert_string_equal(d.configuration_name, "G3/M2");
  assert_int_equal(d.unit_count, 5);
  const int8_t on[5] = {0, 0, 1, 0, 1};
  for (int u = 0; u < 5; u++) {
    assert_int_equal(d.unit_on[u], on[u]);
  }
  assert_true((uint64_t)d.system_fingerprint == rc_system_fingerprint(&sys));
  assert_int_equal(d.plan_steps, 3);
  for (int k = 0; k < 3; k++) {
    assert_int_equal(d.plan_configuration[k], plan.plan[k]);
    assert_true(d.plan_risk[k] == plan.predicted_risk[k]);
  }
  assert_true(d.predicted_risk == 0.0);
  assert_true(d.iterations == 500 && d.decision_s == 0.25 && d.health_sequence == 42);
  assert_string_equal(d.status_text, "planned");

  /* it survives encoding, and reads back as its index */
  unsigned char buf[1024];
  const int size = reconf_decision_t_encoded_size(&d);
  assert_int_equal(reconf_decision_t_encode(buf, 0, (int)sizeof buf, &d), size);
  reconf_decision_t back;
  assert_int_equal(reconf_decision_t_decode(buf, 0, size, &back), size);
  int c = -5;
  assert_int_equal(rc_message_decision_read(&back, &sys, 13, &c, f->why, sizeof f->why), RC_OK);
  assert_int_equal(c, e3_m2);
  reconf_decision_t_decode_cleanup(&back);

  /* a fallback: the configuration, no plan beyond, risks not predicted */
  const int standard = rc_system_standard(&sys);
  assert_int_equal(standard, 20);
  rc_message_decision_fill(&d, &storage, &sys, NULL, standard, "m1", 13, 42, 7, 3, "fallback");
  assert_int_equal(d.configuration, standard);
  assert_string_equal(d.configuration_name, "G1+G2+G3/M1+M2");
  for (int u = 0; u < 5; u++) {
    assert_int_equal(d.unit_on[u], 1);
  }
  assert_int_equal(d.plan_steps, 1);
  assert_int_equal(d.plan_configuration[0], standard);
  assert_true(d.predicted_risk < 0.0 && d.plan_risk[0] < 0.0);
  assert_int_equal(d.status_code, 3);

  /* none allowed: index -1, "none", every unit off */
  rc_message_decision_fill(&d, &storage, &sys, NULL, -1, "m1", 13, 42, 7, 1, "fallback");
  assert_int_equal(d.configuration, -1);
  assert_string_equal(d.configuration_name, "none");
  for (int u = 0; u < 5; u++) {
    assert_int_equal(d.unit_on[u], 0);
  }
  assert_int_equal(d.plan_configuration[0], -1);
}

/* The root's alternatives ride along with a planned decision, survive
 * encoding, and every field is checked on reading. */
static void decision_alternatives_are_sent_and_checked(void **state) {
  fixture_t *f = *state;
  rc_system_t sys;
  three_gensets(&sys);
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t n = rc_system_allowed_list(&sys, 13, allowed);
  assert_true(n >= 3);
  static rc_plan_t plan;
  memset(&plan, 0, sizeof plan);
  plan.steps = 3;
  plan.chosen = plan.plan[0] = plan.plan[1] = plan.plan[2] = allowed[1];
  plan.stats.iterations = 500;
  rc_alternative_t alt[RC_MAX_CONFIGURATIONS];
  for (size_t k = 0; k < n; k++) {
    alt[k] = (rc_alternative_t){.configuration = allowed[k], .visits = k == 1 ? 500 - (n - 1) : 1,
                                .value = -0.5, .continuation_risk = 0.5 * (double)(k % 3),
                                .continuation_success = 0.25 * (double)(k % 3),
                                .continuation_exact = k == 1, .chosen = k == 1};
  }
  alt[0].continuation_risk = NAN; /* none: sent as -1 */
  alt[0].continuation_success = NAN;
  static reconf_decision_t d;
  static rc_decision_storage_t storage;
  rc_message_decision_fill(&d, &storage, &sys, &plan, -1, "m1", 13, 42, 7, 0, "planned");
  assert_int_equal(d.alternative_count, 0); /* not explained: none */
  int c = -5;
  assert_int_equal(rc_message_decision_read(&d, &sys, 13, &c, f->why, sizeof f->why), RC_OK);
  rc_message_decision_explain(&d, &storage, alt, n);
  assert_int_equal(d.alternative_count, (int)n);
  assert_true(d.alternative_continuation_risk[0] == -1.0);
  assert_true(d.alternative_continuation_risk[2] == 1.0 && d.alternative_exact[1] == 1);
  assert_true(d.alternative_continuation_success[0] == -1.0);
  assert_true(d.alternative_continuation_success[2] == 0.5);

  static unsigned char buf[1 << 15];
  const int size = reconf_decision_t_encoded_size(&d);
  assert_int_equal(reconf_decision_t_encode(buf, 0, (int)sizeof buf, &d), size);
  reconf_decision_t back;
  assert_int_equal(rc_message_decision_decode(buf, (size_t)size, &back, f->why, sizeof f->why),
                   RC_OK);
  assert_int_equal(back.alternative_count, (int)n);
  for (size_t k = 0; k < n; k++) {
    assert_int_equal(back.alternative_configuration[k], allowed[k]);
    assert_true(back.alternative_visits[k] == (int64_t)alt[k].visits);
    assert_true(back.alternative_value[k] == -0.5);
  }
  assert_int_equal(rc_message_decision_read(&back, &sys, 13, &c, f->why, sizeof f->why), RC_OK);
  assert_int_equal(c, allowed[1]);
  reconf_decision_t_decode_cleanup(&back);

  /* each broken field is refused, naming it */
  static const struct {
    const char *field;
    int which;
  } broken[] = {{"alternative_count", 0}, {"alternative_configuration", 1},
                {"alternative_visits", 2}, {"alternative_visits", 3},
                {"alternative_value", 4}, {"alternative_value", 5},
                {"alternative_continuation_risk", 6}, {"alternative_continuation_risk", 7},
                {"alternative_exact", 8}, {"alternative_visits", 9},
                {"alternative_continuation_success", 10},
                {"alternative_continuation_success", 11}};
  for (size_t b = 0; b < sizeof broken / sizeof broken[0]; b++) {
    rc_message_decision_explain(&d, &storage, alt, n);
    switch (broken[b].which) {
    case 0: d.alternative_count = (int16_t)(n - 1); break;
    case 1: storage.alt_configuration[2] = storage.alt_configuration[1]; break;
    case 2: storage.alt_visits[0] = -1; break;
    case 3: storage.alt_visits[0] = 2; break; /* 501 > iterations */
    case 4: storage.alt_value[1] = NAN; break;
    case 5: storage.alt_value[1] = 0.25; break;
    case 6: storage.alt_risk[1] = -0.5; break;
    case 7: storage.alt_risk[1] = 3.5; break; /* over plan_steps */
    case 10: storage.alt_success[2] = 1.5; break;
    case 11: storage.alt_success[2] = NAN; break;
    case 9: /* each within iterations, their sum past INT64_MAX (found by fuzz_messages) */
      d.iterations = INT64_MAX;
      for (size_t k = 0; k < n; k++) {
        storage.alt_visits[k] = INT64_MAX - 1;
      }
      break;
    default: storage.alt_exact[1] = 2; break;
    }
    assert_int_equal(rc_message_decision_read(&d, &sys, 13, &c, f->why, sizeof f->why),
                     RC_E_INVALID_ARG);
    assert_non_null(strstr(f->why, broken[b].field));
  }
}

/* On a system with reconfiguration constraints the sender's history may
 * admit fewer alternatives than the step allows: any of them in index
 * order is read, if the decision's configuration is among them. */
static void constrained_decision_alternatives_may_be_fewer(void **state) {
  fixture_t *f = *state;
  rc_system_t sys = f->scenario.system;
  sys.max_switches = 2;
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t n = rc_system_allowed_list(&sys, 3, allowed);
  assert_true(n >= 4);
  static rc_plan_t plan;
  memset(&plan, 0, sizeof plan);
  plan.steps = 2;
  plan.chosen = plan.plan[0] = plan.plan[1] = allowed[2];
  plan.stats.iterations = 10;
  rc_alternative_t alt[3];
  const size_t picked[3] = {0, 2, 3};
  for (size_t k = 0; k < 3; k++) {
    alt[k] = (rc_alternative_t){.configuration = allowed[picked[k]], .visits = 1, .value = -0.5,
                                .continuation_risk = 0.5, .chosen = k == 1};
  }
  static reconf_decision_t d;
  static rc_decision_storage_t storage;
  rc_message_decision_fill(&d, &storage, &sys, &plan, -1, "m1", 3, 42, 7, 0, "planned");
  rc_message_decision_explain(&d, &storage, alt, 3);
  int c = -5;
  assert_int_equal(rc_message_decision_read(&d, &sys, 3, &c, f->why, sizeof f->why), RC_OK);
  assert_int_equal(c, allowed[2]);
  /* out of order, or without the decision's configuration: refused */
  storage.alt_configuration[0] = (int16_t)allowed[3];
  assert_int_equal(rc_message_decision_read(&d, &sys, 3, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "alternative_configuration"));
  storage.alt_configuration[0] = (int16_t)allowed[0];
  storage.alt_configuration[1] = (int16_t)allowed[1];
  assert_int_equal(rc_message_decision_read(&d, &sys, 3, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "not among them"));
  /* without constraints the alternatives must be every allowed configuration */
  sys.max_switches = 0;
  d.system_fingerprint = (int64_t)rc_system_fingerprint(&sys);
  storage.alt_configuration[1] = (int16_t)allowed[2];
  assert_int_equal(rc_message_decision_read(&d, &sys, 3, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "alternative_count"));
}

/* The simulator's check of a decision: the system, the step's allowed
 * configurations, and the name and units agreeing with the index. */
static void decision_read_checks_against_the_system(void **state) {
  fixture_t *f = *state;
  rc_system_t sys = f->scenario.system;
  const int m2 = rc_system_find_unit(&sys, "M2");
  assert_true(m2 >= 0);
  sys.maintenance[m2] = 1u << 5; /* M2 out of service on step 5 (0-based) */
  int e1_m2 = -1, e1_m1 = -1;
  assert_int_equal(rc_system_configuration_parse(&sys, "E1/M2", &e1_m2), RC_OK);
  assert_int_equal(rc_system_configuration_parse(&sys, "E1/M1", &e1_m1), RC_OK);
  reconf_decision_t d;
  rc_decision_storage_t storage;
  int c = -5;

  rc_message_decision_fill(&d, &storage, &sys, NULL, e1_m2, "m1", 5, 1, 7, 1, "x");
  assert_int_equal(rc_message_decision_read(&d, &sys, 4, &c, f->why, sizeof f->why), RC_OK);
  assert_int_equal(c, e1_m2);
  c = -5;
  assert_int_equal(rc_message_decision_read(&d, &sys, 5, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "(E1/M2) is not allowed at step 5"));
  assert_int_equal(c, -5);

  rc_message_decision_fill(&d, &storage, &sys, NULL, e1_m1, "m1", 5, 1, 7, 1, "x");
  assert_int_equal(rc_message_decision_read(&d, &sys, 5, &c, f->why, sizeof f->why), RC_OK);
  /* the reference without maintenance is another system */
  assert_int_equal(
      rc_message_decision_read(&d, &f->scenario.system, 5, &c, f->why, sizeof f->why),
      RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "another system"));

  const reconf_decision_t good = d;
  d = good, d.configuration = 9;
  assert_int_equal(rc_message_decision_read(&d, &sys, 5, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "configuration 9 outside -1..8"));
  d = good, d.configuration = -1;
  assert_int_equal(rc_message_decision_read(&d, &sys, 5, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "-1 (none)"));
  d = good, d.configuration_name = "E1/M2";
  assert_int_equal(rc_message_decision_read(&d, &sys, 5, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "configuration_name 'E1/M2'"));
  int8_t wrong_on[4] = {1, 1, 1, 0};
  d = good, d.unit_on = wrong_on;
  assert_int_equal(rc_message_decision_read(&d, &sys, 5, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "unit_on[1] (E2)"));
  d = good, d.unit_count = 5;
  assert_int_equal(rc_message_decision_read(&d, &sys, 5, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "unit_count 5"));
  assert_int_equal(c, e1_m1);
}

/* An advice on the last three steps of the reference. */
static rc_advice_t sample_advice(const fixture_t *f) {
  rc_advice_t a = {.sought = 1, .reached = 1, .step = 13, .steps = 16, .success_before = 0.5,
                   .success = 0.95, .lowered_m = 1260.0, .given_up_m = 1260.0,
                   .changed_steps = 1, .seconds = 0.25};
  memcpy(a.speed_mps, f->scenario.speed_mps, 16 * sizeof(double));
  a.speed_mps[15] -= 0.1;
  for (size_t k = 0; k < 3; k++) {
    a.plan.plan[k] = rc_system_standard(&f->scenario.system);
    a.plan.predicted_risk[k] = 0.01 * (double)k;
  }
  a.plan.steps = 3;
  return a;
}

/* Encoded, then through the checked decoder and the read. */
static rc_status_t advice_round_trip(fixture_t *f, const reconf_advice_t *msg, double *speed,
                                     size_t *steps) {
  unsigned char buf[4096];
  const int size = reconf_advice_t_encoded_size(msg);
  assert_true(size > 0 && size <= (int)sizeof buf);
  assert_int_equal(reconf_advice_t_encode(buf, 0, size, msg), size);
  reconf_advice_t back;
  rc_status_t st = rc_message_advice_decode(buf, (size_t)size, &back, f->why, sizeof f->why);
  if (st != RC_OK) {
    return st;
  }
  st = rc_message_advice_read(&back, &f->scenario.system, 13, f->scenario.speed_mps, speed,
                              steps, f->why, sizeof f->why);
  reconf_advice_t_decode_cleanup(&back);
  return st;
}

static void advice_round_trips_and_bad_fields_are_refused(void **state) {
  fixture_t *f = *state;
  const rc_advice_t a = sample_advice(f);
  reconf_advice_t msg;
  rc_advice_storage_t storage;
  rc_message_advice_fill(&msg, &storage, &f->scenario.system, &a, "m1", 7, 1);
  double speed[RC_MAX_STEPS];
  size_t steps = 0;
  assert_int_equal(advice_round_trip(f, &msg, speed, &steps), RC_OK);
  assert_int_equal(steps, 16);
  assert_memory_equal(speed, a.speed_mps, 16 * sizeof(double));
  assert_int_equal(msg.speed_count, 3);
  reconf_advice_t bad = msg;
  bad.system_fingerprint ^= 1;
  assert_int_equal(advice_round_trip(f, &bad, speed, &steps), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "system_fingerprint"));
  bad = msg;
  bad.step = 12;
  assert_int_equal(advice_round_trip(f, &bad, speed, &steps), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "step"));
  bad = msg;
  bad.success = 1.5;
  assert_int_equal(advice_round_trip(f, &bad, speed, &steps), RC_E_INVALID_ARG);
  bad = msg;
  bad.given_up_m = bad.lowered_m + 1.0;
  assert_int_equal(advice_round_trip(f, &bad, speed, &steps), RC_E_INVALID_ARG);
  bad = msg;
  bad.added_steps = 4;
  assert_int_equal(advice_round_trip(f, &bad, speed, &steps), RC_E_INVALID_ARG);
  double nan_speed[3] = {4.2, NAN, 6.0};
  bad = msg;
  bad.speed_mps = nan_speed;
  assert_int_equal(advice_round_trip(f, &bad, speed, &steps), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "speed_mps[1]"));
  int16_t configs[3] = {0, 9, 0}; /* the reference has 9 configurations: 0..8 */
  bad = msg;
  bad.plan_configuration = configs;
  assert_int_equal(advice_round_trip(f, &bad, speed, &steps), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "plan_configuration[1]"));
  /* truncated bytes never reach lcm-gen's decoder */
  unsigned char buf[4096];
  const int size = reconf_advice_t_encoded_size(&msg);
  assert_int_equal(reconf_advice_t_encode(buf, 0, size, &msg), size);
  reconf_advice_t back;
  assert_int_equal(rc_message_advice_decode(buf, (size_t)size - 1, &back, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
}

/* Every entry point refuses a NULL where it needs an object, and a NULL
 * buffer with a non-zero size, before reading anything. */
static void null_arguments_are_refused_by_every_message_call(void **state) {
  fixture_t *f = *state;
  const rc_system_t *sys = &f->scenario.system;
  const rc_vessel_params_t *v = &f->scenario.vessel;
  reconf_mission_t m = mission_msg(f, "m1", 16, 0);
  assert_int_equal(rc_message_mission_apply(NULL, &m, v, sys, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_mission_apply(&f->mission, NULL, v, sys, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_mission_apply(&f->mission, &m, NULL, sys, NULL, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_message_mission_apply(&f->mission, &m, v, NULL, NULL, 0), RC_E_INVALID_ARG);
  /* a bad message with nowhere to say why is still refused */
  m.mission_id = "";
  assert_int_equal(rc_message_mission_apply(&f->mission, &m, v, sys, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_mission_apply(&f->mission, &m, v, sys, f->why, 0), RC_E_INVALID_ARG);

  reconf_health_estimate_t h;
  assert_int_equal(rc_message_health_decode("x", 1, 1, NULL, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_health_decode(NULL, 1, 1, &h, NULL, 0), RC_E_INVALID_ARG);
  reconf_mission_t mo;
  reconf_decision_t d;
  reconf_status_t s;
  reconf_advice_t a;
  assert_int_equal(rc_message_mission_decode("x", 1, NULL, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_mission_decode(NULL, 1, &mo, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_decision_decode("x", 1, NULL, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_decision_decode(NULL, 1, &d, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_status_decode("x", 1, NULL, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_status_decode(NULL, 1, &s, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_advice_decode("x", 1, NULL, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_advice_decode(NULL, 1, &a, NULL, 0), RC_E_INVALID_ARG);

  const rc_mission_state_t *ms = &f->mission;
  assert_int_equal(rc_message_health_read(NULL, ms, sys, 0, &f->out, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_health_read(&f->msg, NULL, sys, 0, &f->out, NULL, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_message_health_read(&f->msg, ms, NULL, 0, &f->out, NULL, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_message_health_read(&f->msg, ms, sys, 0, NULL, NULL, 0), RC_E_INVALID_ARG);

  assert_int_equal(rc_message_health_fill(NULL, sys, &f->out, "m1", 1, 0, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_health_fill(&h, NULL, &f->out, "m1", 1, 0, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_health_fill(&h, sys, NULL, "m1", 1, 0, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_health_fill(&h, sys, &f->out, NULL, 1, 0, 0), RC_E_INVALID_ARG);

  int c = 0;
  assert_int_equal(rc_message_decision_read(NULL, sys, 0, &c, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_decision_read(&d, NULL, 0, &c, NULL, 0), RC_E_INVALID_ARG);
  assert_int_equal(rc_message_decision_read(&d, sys, 0, NULL, NULL, 0), RC_E_INVALID_ARG);

  double speed[RC_MAX_STEPS];
  size_t steps = 0;
  const double *cur = f->scenario.speed_mps;
  assert_int_equal(rc_message_advice_read(NULL, sys, 0, cur, speed, &steps, NULL, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_message_advice_read(&a, NULL, 0, cur, speed, &steps, NULL, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_message_advice_read(&a, sys, 0, NULL, speed, &steps, NULL, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_message_advice_read(&a, sys, 0, cur, NULL, &steps, NULL, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_message_advice_read(&a, sys, 0, cur, speed, NULL, NULL, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_message_advice_read(&a, sys, RC_MAX_STEPS, cur, speed, &steps, NULL, 0),
                   RC_E_INVALID_ARG);
}

/* The mission rules the other test does not reach: missing arrays, a
 * negative first step, an update of another length. */
static void missions_with_missing_arrays_are_refused(void **state) {
  fixture_t *f = *state;
  const rc_mission_state_t before = f->mission;
  double one[16] = {1.0};
  reconf_mission_t m = mission_msg(f, "m2", 16, 0);
  m.speed_mps = NULL;
  assert_int_equal(apply(f, m), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "speed_count"));
  m = mission_msg(f, "m2", 16, 0), m.speed_sd_count = 16, m.speed_sd_mps = NULL;
  assert_int_equal(apply(f, m), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "speed_sd_count 16"));
  m = mission_msg(f, "m2", 16, 0), m.sea_state_count = 1, m.sea_state_weight = one;
  assert_int_equal(apply(f, m), RC_E_INVALID_ARG); /* no factors */
  assert_non_null(strstr(f->why, "sea_state_count 1"));
  m.sea_state_weight = NULL, m.sea_state_speed_factor = one;
  assert_int_equal(apply(f, m), RC_E_INVALID_ARG);
  m = mission_msg(f, "m1", 16, -1);
  assert_int_equal(apply(f, m), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "first_step -1"));
  m = mission_msg(f, "m1", 17, 0);
  assert_int_equal(apply(f, m), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "differs from the known mission's 16"));
  assert_memory_equal(&f->mission, &before, sizeof before);
}

/* The estimate rules the other tests do not reach: no id, no parameters,
 * weights whose sum overflows; filling from an empty or foreign set. */
static void estimates_with_missing_parts_are_refused(void **state) {
  fixture_t *f = *state;
  const reconf_health_estimate_t good = f->msg;
  f->msg.mission_id = NULL;
  assert_int_equal(read_health(f, 9), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "mission_id '' is not the known mission 'm1'"));
  f->msg = good, f->msg.params = NULL;
  assert_int_equal(read_health(f, 9), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "params: missing"));
  double huge[N] = {1e308, 1e308, 1e308, 1e308}; /* each finite, their sum not */
  f->msg = good, f->msg.weight_count = N, f->msg.weights = huge;
  assert_int_equal(read_health(f, 9), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "sum must be positive and finite"));
  assert_int_equal(f->out.count, 0); /* nothing was read */

  reconf_health_estimate_t h;
  assert_int_equal(rc_message_health_fill(&h, &f->scenario.system, &f->out, "m1", 1, 0, 0),
                   RC_E_INVALID_ARG); /* f->out is empty */
  rc_system_t other;
  three_gensets(&other);
  assert_int_equal(rc_message_health_fill(&h, &other, &f->out, "m1", 1, 0, 0),
                   RC_E_SIZE_MISMATCH);
}

/* A decision's name, units and alternatives each missing or of the wrong
 * count is refused; a step that allows no configuration reads as -1. */
static void decisions_with_missing_parts_are_refused(void **state) {
  fixture_t *f = *state;
  rc_system_t sys = f->scenario.system;
  reconf_decision_t d;
  rc_decision_storage_t storage;
  int c = -5;
  rc_message_decision_fill(&d, &storage, &sys, NULL, 0, "m1", 2, 1, 7, 1, "x");
  const reconf_decision_t good = d;
  d.configuration_name = NULL;
  assert_int_equal(rc_message_decision_read(&d, &sys, 2, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "configuration_name ''"));
  d = good, d.unit_count = -1;
  assert_int_equal(rc_message_decision_read(&d, &sys, 2, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  d = good, d.unit_on = NULL;
  assert_int_equal(rc_message_decision_read(&d, &sys, 2, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "unit_count 4"));
  /* each alternatives array missing in turn, then a negative count */
  rc_alternative_t alt[RC_MAX_CONFIGURATIONS];
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t n = rc_system_allowed_list(&sys, 2, allowed);
  for (size_t k = 0; k < n; k++) {
    alt[k] = (rc_alternative_t){.configuration = allowed[k], .visits = 0, .value = NAN,
                                .continuation_risk = 0.0, .continuation_success = 1.0};
  }
  for (int missing = 0; missing <= 6; missing++) {
    d = good;
    rc_message_decision_explain(&d, &storage, alt, n);
    assert_true(storage.alt_value[0] == 0.0); /* no visits: value 0 */
    void *arrays[] = {&d.alternative_configuration, &d.alternative_visits,
                      &d.alternative_value, &d.alternative_continuation_risk,
                      &d.alternative_continuation_success, &d.alternative_exact};
    if (missing < 6) {
      memset(arrays[missing], 0, sizeof(void *));
    } else {
      d.alternative_count = -1;
    }
    assert_int_equal(rc_message_decision_read(&d, &sys, 2, &c, f->why, sizeof f->why),
                     RC_E_INVALID_ARG);
    assert_non_null(strstr(f->why, "alternative_count"));
  }
  assert_int_equal(c, -5);
  /* both engines in maintenance at step 2: nothing is allowed, -1 is right */
  sys.maintenance[0] = sys.maintenance[1] = 1u << 2;
  assert_int_equal(rc_system_allowed_list(&sys, 2, allowed), 0);
  rc_message_decision_fill(&d, &storage, &sys, NULL, -1, "m1", 2, 1, 7, 1, "x");
  assert_int_equal(rc_message_decision_read(&d, &sys, 2, &c, f->why, sizeof f->why), RC_OK);
  assert_int_equal(c, -1);
}

/* Every scalar rule of an advice, one bad field at a time, read directly. */
static void advice_fields_are_each_checked(void **state) {
  fixture_t *f = *state;
  rc_system_t sys = f->scenario.system;
  const rc_advice_t a = sample_advice(f);
  reconf_advice_t good;
  rc_advice_storage_t storage;
  rc_message_advice_fill(&good, &storage, &sys, &a, "m1", 7, 1);
  double speed[RC_MAX_STEPS];
  size_t steps = 0;
  const double *cur = f->scenario.speed_mps;
  assert_int_equal(rc_message_advice_read(&good, &sys, 13, cur, speed, &steps, f->why,
                                          sizeof f->why),
                   RC_OK);
  const struct {
    int field;
    double value;
    const char *needle;
  } bad[] = {
      {0, -1, "step -1"},           {1, 0, "speed_count 0"},
      {1, 52, "speed_count 52"},    {2, -0.1, "success_before"},
      {3, NAN, "success_before"},   {4, NAN, "lowered_m"},
      {5, -1.0, "lowered_m"},       {6, -1, "added_steps -1"},
      {7, -1, "changed_steps -1"},  {7, 4, "changed_steps 4"},
      {8, INFINITY, "advice_s"},    {9, -0.5, "speed_mps[2]"},
      {10, -2, "plan_configuration[2] -2"}, {11, 1.5, "plan_risk[2]"},
  };
  for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
    reconf_advice_t msg = good;
    rc_advice_storage_t s = storage;
    msg.speed_mps = s.speed, msg.plan_configuration = s.configuration, msg.plan_risk = s.risk;
    const double x = bad[b].value;
    switch (bad[b].field) {
    case 0: msg.step = (int32_t)x; break;
    case 1: msg.speed_count = (int32_t)x; break;
    case 2: msg.success_before = x; break;
    case 3: msg.success = x; break;
    case 4: msg.lowered_m = x; break;
    case 5: msg.given_up_m = x; break;
    case 6: msg.added_steps = (int32_t)x; break;
    case 7: msg.changed_steps = (int32_t)x; break;
    case 8: msg.advice_s = x; break;
    case 9: s.speed[2] = x; break;
    case 10: s.configuration[2] = (int16_t)x; break;
    default: s.risk[2] = x; break;
    }
    steps = 0;
    assert_int_equal(rc_message_advice_read(&msg, &sys, 13, cur, speed, &steps, f->why,
                                            sizeof f->why),
                     RC_E_INVALID_ARG);
    if (strstr(f->why, bad[b].needle) == NULL) {
      fail_msg("case %zu: '%s' does not say '%s'", b, f->why, bad[b].needle);
    }
    assert_int_equal(steps, 0);
  }
  /* a plan through a step where its configuration's unit is in maintenance */
  sys.maintenance[0] = 1u << 14;
  good.system_fingerprint = (int64_t)rc_system_fingerprint(&sys);
  assert_int_equal(rc_message_advice_read(&good, &sys, 13, cur, speed, &steps, f->why,
                                          sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "plan_configuration[1]"));
  assert_non_null(strstr(f->why, "not allowed at step 14"));
}

/* The edges of what is accepted and how it is sent: an id one byte too
 * long, a negative dimension, a plan of no steps (sent as one), an
 * alternative whose value is not finite (sent as 0), more alternatives
 * than a constrained step allows, an advice that plans no configuration
 * (-1) or a speed past the limit. */
static void message_edges_are_read_and_sent_as_documented(void **state) {
  fixture_t *f = *state;
  char long_id[RC_MISSION_ID_MAX + 1];
  memset(long_id, 'a', RC_MISSION_ID_MAX);
  long_id[RC_MISSION_ID_MAX] = '\0';
  assert_int_equal(apply(f, mission_msg(f, long_id, 16, 0)), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "mission_id"));
  long_id[RC_MISSION_ID_MAX - 1] = '\0'; /* 63 characters: fits */
  assert_int_equal(apply(f, mission_msg(f, long_id, 16, 0)), RC_OK);
  assert_string_equal(f->mission.id, long_id);
  assert_int_equal(apply(f, mission_msg(f, "m1", 16, 0)), RC_OK);
  f->msg.param_dim = -1;
  assert_int_equal(read_health(f, 9), RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "param_dim -1"));

  rc_system_t sys = f->scenario.system;
  static rc_plan_t plan;
  memset(&plan, 0, sizeof plan);
  plan.chosen = 1, plan.plan[0] = 1, plan.stats.iterations = 4;
  reconf_decision_t d;
  static rc_decision_storage_t storage;
  rc_message_decision_fill(&d, &storage, &sys, &plan, -1, "m1", 2, 1, 7, 0, "planned");
  assert_int_equal(d.plan_steps, 1);
  assert_int_equal(d.plan_configuration[0], 1);
  const rc_alternative_t nan_value = {.configuration = 1, .visits = 4, .value = NAN,
                                      .continuation_risk = NAN, .continuation_success = NAN};
  rc_message_decision_explain(&d, &storage, &nan_value, 1);
  assert_true(storage.alt_value[0] == 0.0 && storage.alt_risk[0] == -1.0);
  /* constrained: more alternatives than the step allows is a count error */
  sys.max_switches = 2;
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t n = rc_system_allowed_list(&sys, 2, allowed);
  rc_alternative_t alt[RC_MAX_CONFIGURATIONS + 1];
  for (size_t k = 0; k <= n; k++) {
    alt[k] = (rc_alternative_t){.configuration = allowed[k % n], .value = -0.5,
                                .continuation_risk = 0.5};
  }
  plan.chosen = plan.plan[0] = allowed[0];
  rc_message_decision_fill(&d, &storage, &sys, &plan, -1, "m1", 2, 1, 7, 0, "planned");
  rc_message_decision_explain(&d, &storage, alt, n + 1);
  int c = -5;
  assert_int_equal(rc_message_decision_read(&d, &sys, 2, &c, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "alternative_count"));

  rc_advice_t a = sample_advice(f);
  a.plan.plan[2] = -1; /* no configuration planned at the last step */
  reconf_advice_t msg;
  rc_advice_storage_t s;
  rc_message_advice_fill(&msg, &s, &f->scenario.system, &a, "m1", 7, 1);
  double speed[RC_MAX_STEPS];
  size_t steps = 0;
  assert_int_equal(rc_message_advice_read(&msg, &f->scenario.system, 13, f->scenario.speed_mps,
                                          speed, &steps, f->why, sizeof f->why),
                   RC_OK);
  assert_int_equal(steps, 16);
  s.speed[0] = RC_MAX_SPEED_MPS + 1.0;
  assert_int_equal(rc_message_advice_read(&msg, &f->scenario.system, 13, f->scenario.speed_mps,
                                          speed, &steps, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "speed_mps[0]"));
}

/* A demand mission (RC_MISSION_DEMANDS): the message's values are stage
 * 0's demands, so 400 is accepted where a speed of 400 m/s is not, up to
 * RC_MAX_DEMAND, refused past it naming stage 0's unit; the mission is
 * rc_mission_build_demands' with the message's standard deviations, and
 * its sea states scale the demands. An unknown form is refused. */
static void demand_missions_take_demands_in_stage_0s_unit(void **state) {
  fixture_t *f = *state;
  rc_system_t sys = f->scenario.system;
  snprintf(sys.stage[0].unit, RC_STAGE_UNIT_MAX, "m^3/h");
  double demand[16], sd[16];
  for (int t = 0; t < 16; t++) {
    demand[t] = 400.0 + 35.0 * t;
    sd[t] = t % 3 ? 0.0 : 60.0; /* above any speed's */
  }
  demand[5] = RC_MAX_DEMAND;
  reconf_mission_t m = mission_msg(f, "d1", 16, 0);
  m.speed_mps = demand;
  m.speed_sd_count = 16;
  m.speed_sd_mps = sd;
  rc_mission_state_t st;
  memset(&st, 0, sizeof st);
  assert_int_equal(rc_message_mission_apply_form(&st, &m, RC_MISSION_DEMANDS, &f->scenario.vessel,
                                                 &sys, f->why, sizeof f->why),
                   RC_OK);
  assert_true(st.known);
  rc_mission_t expected;
  assert_int_equal(rc_mission_build_demands(&expected, &sys, demand, 16), RC_OK);
  assert_int_equal(rc_mission_set_speed_sd(&expected, sd, 16), RC_OK);
  assert_memory_equal(&st.mission, &expected, sizeof expected);
  assert_int_equal(st.mission.form, RC_MISSION_DEMANDS);
  assert_true(st.mission.demand[1].stage[0] == 435.0);
  /* the same values as speeds are refused, in m/s */
  rc_mission_state_t speeds;
  memset(&speeds, 0, sizeof speeds);
  assert_int_equal(rc_message_mission_apply_form(&speeds, &m, RC_MISSION_SPEEDS,
                                                 &f->scenario.vessel, &sys, f->why,
                                                 sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "0 to 50 m/s"));
  assert_false(speeds.known);
  /* an update keeps the steps before it; its sea states scale the demands */
  double later[6] = {100.0, 200.0, 300.0, 400.0, 500.0, 600.0};
  double w[2] = {1.0, 1.0}, fac[2] = {0.5, 1.5};
  reconf_mission_t update = mission_msg(f, "d1", 16, 10);
  update.speed_mps = later;
  update.sea_state_count = 2;
  update.sea_state_weight = w;
  update.sea_state_speed_factor = fac;
  assert_int_equal(rc_message_mission_apply_form(&st, &update, RC_MISSION_DEMANDS,
                                                 &f->scenario.vessel, &sys, f->why,
                                                 sizeof f->why),
                   RC_OK);
  assert_true(st.mission.speed_mps[9] == demand[9] && st.mission.speed_sd_mps[9] == sd[9]);
  assert_true(st.mission.speed_mps[10] == 100.0 && st.mission.speed_sd_mps[10] == 0.0);
  assert_int_equal(st.mission.sea_states, 2);
  assert_true(st.mission.demand_bound[11].stage[0] == 1.5 * 200.0);
  /* past the largest demand: refused naming the unit, nothing changed */
  const rc_mission_state_t before = st;
  const double bad[] = {RC_MAX_DEMAND * (1.0 + 1e-12), 2e9, -1.0, NAN};
  for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
    demand[4] = bad[b];
    assert_int_equal(rc_message_mission_apply_form(&st, &m, RC_MISSION_DEMANDS,
                                                   &f->scenario.vessel, &sys, f->why,
                                                   sizeof f->why),
                     RC_E_INVALID_ARG);
    assert_non_null(strstr(f->why, "speed_mps[4]"));
    assert_non_null(strstr(f->why, "0 to 1e+09 m^3/h"));
    assert_memory_equal(&st, &before, sizeof st);
  }
  demand[4] = 10.0;
  sd[3] = 2e9;
  assert_int_equal(rc_message_mission_apply_form(&st, &m, RC_MISSION_DEMANDS, &f->scenario.vessel,
                                                 &sys, f->why, sizeof f->why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(f->why, "speed_sd_mps[3]"));
  assert_non_null(strstr(f->why, "m^3/h"));
  sd[3] = 0.0;
  for (int form = -1; form <= 2; form += 3) { /* the caller's error, not the message's */
    f->why[0] = '\0';
    assert_int_equal(rc_message_mission_apply_form(&st, &m, (rc_mission_form_t)form,
                                                   &f->scenario.vessel, &sys, f->why,
                                                   sizeof f->why),
                     RC_E_INVALID_ARG);
    assert_string_equal(f->why, "");
  }
  assert_memory_equal(&st, &before, sizeof st);
  /* the whole mission again from step 0: accepted */
  assert_int_equal(rc_message_mission_apply_form(&st, &m, RC_MISSION_DEMANDS, &f->scenario.vessel,
                                                 &sys, f->why, sizeof f->why),
                   RC_OK);
  assert_true(st.mission.speed_mps[4] == 10.0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(new_mission_is_converted_with_the_vessel_model, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(update_replaces_speeds_from_first_step, setup, teardown),
      cmocka_unit_test_setup_teardown(missions_carry_speed_standard_deviations, setup, teardown),
      cmocka_unit_test_setup_teardown(missions_carry_sea_states, setup, teardown),
      cmocka_unit_test_setup_teardown(demand_missions_take_demands_in_stage_0s_unit, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(bad_missions_are_rejected_and_change_nothing, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(good_estimate_is_copied_exactly, setup, teardown),
      cmocka_unit_test_setup_teardown(bad_estimates_are_rejected_and_change_nothing, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(estimate_for_another_system_is_rejected_with_the_reason,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(three_genset_estimate_round_trips, setup, teardown),
      cmocka_unit_test_setup_teardown(raw_estimate_bytes_are_checked_before_decoding, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(decision_carries_names_units_and_the_plan, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(decision_read_checks_against_the_system, setup, teardown),
      cmocka_unit_test_setup_teardown(advice_round_trips_and_bad_fields_are_refused, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(constrained_decision_alternatives_may_be_fewer, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(decision_alternatives_are_sent_and_checked, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(null_arguments_are_refused_by_every_message_call, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(missions_with_missing_arrays_are_refused, setup, teardown),
      cmocka_unit_test_setup_teardown(estimates_with_missing_parts_are_refused, setup, teardown),
      cmocka_unit_test_setup_teardown(decisions_with_missing_parts_are_refused, setup, teardown),
      cmocka_unit_test_setup_teardown(advice_fields_are_each_checked, setup, teardown),
      cmocka_unit_test_setup_teardown(message_edges_are_read_and_sent_as_documented, setup,
                                      teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
