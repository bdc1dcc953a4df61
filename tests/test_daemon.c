/* reconfd's core on LCM's in-process memq:// provider: a stream of
 * malformed and hostile messages (an estimate for another system among
 * them) is rejected one by one with a status saying why, the daemon keeps
 * running, and a good estimate then gets the same decision the in-process
 * planner gives: for the reference vessel, for a three-genset system, and
 * for the reference with a motor in maintenance, whose decisions never run
 * it on those steps; a planner that misses its deadline answers with the
 * system's fallback for the step. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "daemon.h"
#include "reconf/messages.h"
#include "reconf/reconf.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

#define PARTICLES 20

/* The reference vessel with a third, smaller genset: E1, E2 (108 kW), E3
 * (60 kW); M1, M2 (21 configurations). */
static void three_gensets(rc_system_t *sys) {
  rc_system_reference(sys);
  const rc_unit_t m1 = sys->unit[2], m2 = sys->unit[3];
  sys->unit[2] = sys->unit[0];
  snprintf(sys->unit[2].name, sizeof sys->unit[2].name, "E3");
  sys->unit[2].engine.rated_power_kw = 60.0;
  sys->unit[3] = m1;
  sys->unit[4] = m2;
  sys->units = 5;
  sys->group[0].units = 3;
  sys->group[1].first_unit = 3;
  const char *why = NULL;
  if (rc_system_layout(sys, &why) != RC_OK) {
    fail_msg("three-genset layout: %s", why ? why : "?");
  }
  assert_int_equal(sys->configurations, 21);
}

typedef struct {
  int decisions;
  reconf_decision_t last; /* scalars only */
  int16_t plan[RC_MAX_STEPS];
  double plan_risk[RC_MAX_STEPS];
  int8_t unit_on[RC_MAX_UNITS];
  char name[RC_CONFIGURATION_NAME_MAX];
  int verdict;       /* rc_message_decision_read on the step it answers */
  int read_config;
  char verdict_why[256];
  const rc_system_t *sys;
  int statuses;
  int64_t rejected;
  char last_error[256];
} inbox_t;

static void on_decision(const lcm_recv_buf_t *rbuf, const char *channel,
                        const reconf_decision_t *msg, void *user) {
  (void)rbuf, (void)channel;
  inbox_t *in = user;
  in->decisions++;
  in->last = *msg;
  for (int k = 0; k < msg->plan_steps && k < RC_MAX_STEPS; k++) {
    in->plan[k] = msg->plan_configuration[k];
    in->plan_risk[k] = msg->plan_risk[k];
  }
  for (int u = 0; u < msg->unit_count && u < RC_MAX_UNITS; u++) {
    in->unit_on[u] = msg->unit_on[u];
  }
  snprintf(in->name, sizeof in->name, "%s", msg->configuration_name);
  in->verdict = (int)rc_message_decision_read(msg, in->sys, (size_t)msg->step, &in->read_config,
                                              in->verdict_why, sizeof in->verdict_why);
}

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel, const reconf_status_t *msg,
                      void *user) {
  (void)rbuf, (void)channel;
  inbox_t *in = user;
  in->statuses++;
  in->rejected = msg->rejected;
  snprintf(in->last_error, sizeof in->last_error, "%s", msg->last_error);
}

typedef struct {
  lcm_t *lcm;
  daemon_t *daemon;
  daemon_config_t cfg;
  rc_scenario_t scenario;
  inbox_t in;
  reconf_decision_t_subscription_t *decision_sub;
  reconf_status_t_subscription_t *status_sub;
  /* a good estimate: prior particles of the scenario's system */
  void *set_mem;
  rc_particles_t set;
  reconf_health_estimate_t health;
} fixture_t;

static void pump(fixture_t *f) {
  for (int i = 0; i < 100 && lcm_handle_timeout(f->lcm, 20) > 0; i++) {
  }
}

/* The daemon for `scenario` (with a planner deadline when deadline_ms > 0),
 * and an estimate of its system at `step`. */
static fixture_t *open_fixture_with(const rc_scenario_t *scenario, int32_t step,
                                   double deadline_ms) {
  fixture_t *f = calloc(1, sizeof *f);
  assert_non_null(f);
  f->lcm = lcm_create("memq://");
  assert_non_null(f->lcm);
  daemon_config_default(&f->cfg);
  f->cfg.particles = PARTICLES;
  f->cfg.max_particles = 50;
  f->cfg.iterations = 300;
  f->cfg.memory_mib = 8;
  f->cfg.seed = 4;
  if (deadline_ms > 0.0) {
    f->cfg.iterations = 0;
    f->cfg.deadline_ms = deadline_ms;
  }
  f->scenario = *scenario;
  f->in.sys = &f->scenario.system;
  char why[256];
  f->daemon = daemon_open(f->lcm, &f->cfg, &f->scenario, why, sizeof why);
  if (f->daemon == NULL) {
    fail_msg("daemon_open: %s", why);
  }
  f->decision_sub =
      reconf_decision_t_subscribe(f->lcm, f->cfg.decision_channel, on_decision, &f->in);
  f->status_sub = reconf_status_t_subscribe(f->lcm, f->cfg.status_channel, on_status, &f->in);
  assert_non_null(f->decision_sub);
  assert_non_null(f->status_sub);
  const rc_system_t *sys = &f->scenario.system;
  const size_t bytes = rc_particles_bytes(sys, PARTICLES);
  f->set_mem = malloc(bytes);
  assert_int_equal(rc_particles_init(&f->set, sys, PARTICLES, f->set_mem, bytes), RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, 9);
  assert_int_equal(rc_particles_sample_prior(&f->set, PARTICLES, sys, &rng), RC_OK);
  assert_int_equal(rc_message_health_fill(&f->health, sys, &f->set, "trial", 1, step, 1), RC_OK);
  return f;
}

static fixture_t *open_fixture(const rc_scenario_t *scenario, int32_t step) {
  return open_fixture_with(scenario, step, 0.0);
}

static void close_fixture(fixture_t *f) {
  daemon_close(f->daemon);
  reconf_decision_t_unsubscribe(f->lcm, f->decision_sub);
  reconf_status_t_unsubscribe(f->lcm, f->status_sub);
  lcm_destroy(f->lcm);
  free(f->set_mem);
  free(f);
}

static int setup(void **state) {
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  *state = open_fixture(&scenario, 0);
  return 0;
}

static int teardown(void **state) {
  close_fixture(*state);
  return 0;
}

static void send_mission(fixture_t *f, const char *id) {
  reconf_mission_t m = {.timestamp_us = 1, .mission_id = (char *)(uintptr_t)id,
                        .total_steps = (int32_t)f->scenario.steps, .first_step = 0,
                        .speed_count = (int32_t)f->scenario.steps,
                        .speed_mps = f->scenario.speed_mps};
  assert_int_equal(reconf_mission_t_publish(f->lcm, f->cfg.mission_channel, &m), 0);
  pump(f);
}

static void send_health(fixture_t *f, const reconf_health_estimate_t *h) {
  assert_int_equal(reconf_health_estimate_t_publish(f->lcm, f->cfg.health_channel, h), 0);
  pump(f);
}

static void send_raw(fixture_t *f, const char *channel, const void *data, int size) {
  assert_int_equal(lcm_publish(f->lcm, channel, data, (unsigned)size), 0);
  pump(f);
}

/* One hostile message: rejected, a status says why, no decision. */
static void expect_rejected(fixture_t *f, uint64_t *rejected, const char *needle) {
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.rejected, *rejected + 1);
  *rejected = c.rejected;
  assert_int_equal(f->in.decisions, 0);
  assert_true(f->in.rejected == (int64_t)c.rejected);
  if (strstr(f->in.last_error, needle) == NULL) {
    fail_msg("status '%s' does not mention '%s'", f->in.last_error, needle);
  }
}

/* The last decision is the in-process planner's for the same root, step,
 * previous configuration and seed, and it reads back for the system. */
static void expect_in_process_decision(fixture_t *f, size_t step, int previous) {
  const rc_system_t *sys = &f->scenario.system;
  assert_int_equal(f->in.last.status_code, 0);
  assert_int_equal(f->in.last.step, (int)step);
  assert_int_equal(f->in.last.plan_steps, (int)(f->scenario.steps - step));
  assert_true((uint64_t)f->in.last.system_fingerprint == rc_system_fingerprint(sys));
  if (f->in.verdict != RC_OK) {
    fail_msg("the decision does not read back: %s", f->in.verdict_why);
  }

  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&f->scenario, &mission), RC_OK);
  rc_powerchain_t *tree = rc_powerchain_create(sys, PARTICLES);
  assert_non_null(tree);
  const rc_model_t model = rc_powerchain_model(tree);
  rc_planner_config_t pc;
  rc_planner_config_default(&pc, PARTICLES);
  pc.iterations = f->cfg.iterations;
  const size_t bytes = (size_t)(f->cfg.memory_mib * 1024 * 1024);
  void *arena = malloc(bytes);
  rc_planner_t *p = rc_planner_create(&pc, &model, &model, arena, bytes, NULL);
  assert_non_null(p);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, f->cfg.seed);
  assert_int_equal(rc_planner_plan(p, &f->set, &mission, step, previous, &rng, &plan), RC_OK);

  assert_int_equal(f->in.last.configuration, plan.chosen);
  assert_int_equal(f->in.read_config, plan.chosen);
  char name[RC_CONFIGURATION_NAME_MAX];
  assert_string_equal(f->in.name,
                      rc_system_configuration_name(sys, (size_t)plan.chosen, name, sizeof name));
  assert_int_equal(f->in.last.unit_count, (int)sys->units);
  for (size_t u = 0; u < sys->units; u++) {
    assert_int_equal(f->in.unit_on[u], rc_system_runs(sys, (size_t)plan.chosen, u));
  }
  assert_int_equal(plan.steps, f->scenario.steps - step);
  for (size_t k = 0; k < plan.steps; k++) {
    assert_int_equal(f->in.plan[k], plan.plan[k]);
    assert_true(f->in.plan_risk[k] == plan.predicted_risk[k]);
    assert_true(plan.plan[k] < 0 || rc_system_allowed(sys, (size_t)plan.plan[k], step + k));
  }
  free(arena);
  rc_powerchain_destroy(tree);
}

static void hostile_stream_is_rejected_then_a_good_estimate_is_answered(void **state) {
  fixture_t *f = *state;
  uint64_t rejected = 0;

  send_health(f, &f->health); /* before any mission */
  expect_rejected(f, &rejected, "no mission");

  send_mission(f, "trial");
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.accepted, 1);

  unsigned char junk[64];
  for (size_t i = 0; i < sizeof junk; i++) {
    junk[i] = (unsigned char)(i * 37 + 11);
  }
  send_raw(f, f->cfg.health_channel, junk, sizeof junk);
  expect_rejected(f, &rejected, "not a reconf.health_estimate_t");
  send_raw(f, f->cfg.mission_channel, junk, sizeof junk);
  expect_rejected(f, &rejected, "mission: cannot decode");
  send_raw(f, f->cfg.health_channel, junk, 3); /* shorter than any header */
  expect_rejected(f, &rejected, "health estimate refused before decoding");

  /* a good estimate, truncated */
  const int size = reconf_health_estimate_t_encoded_size(&f->health);
  unsigned char *buf = malloc((size_t)size);
  assert_int_equal(reconf_health_estimate_t_encode(buf, 0, size, &f->health), size);
  send_raw(f, f->cfg.health_channel, buf, size - 9);
  expect_rejected(f, &rejected, "truncated");
  /* a huge particle count, then huge dims, patched into otherwise good bytes */
  unsigned char *huge = malloc((size_t)size);
  const size_t count_at = 24 + 4 + strlen("trial") + 1 + 4 + 8;
  memcpy(huge, buf, (size_t)size);
  huge[count_at] = 0x7f, huge[count_at + 1] = 0xff, huge[count_at + 2] = 0xff;
  send_raw(f, f->cfg.health_channel, huge, size);
  expect_rejected(f, &rejected, "particle_count");
  memcpy(huge, buf, (size_t)size);
  huge[count_at + 4] = 0x7f;
  send_raw(f, f->cfg.health_channel, huge, size);
  expect_rejected(f, &rejected, "state_dim");
  memcpy(huge, buf, (size_t)size);
  huge[count_at + 8] = 0x7f;
  send_raw(f, f->cfg.health_channel, huge, size);
  expect_rejected(f, &rejected, "param_dim");
  /* a mission message on the health channel (wrong type hash) */
  reconf_mission_t m = {.mission_id = "trial", .total_steps = 1, .speed_count = 1,
                        .speed_mps = f->scenario.speed_mps};
  unsigned char mbuf[128];
  const int msize = reconf_mission_t_encode(mbuf, 0, sizeof mbuf, &m);
  assert_true(msize > 0);
  send_raw(f, f->cfg.health_channel, mbuf, msize);
  expect_rejected(f, &rejected, "health estimate");

  /* decodable but invalid estimates */
  reconf_health_estimate_t bad = f->health;
  bad.mission_id = "someone-else";
  send_health(f, &bad);
  expect_rejected(f, &rejected, "mission_id");
  bad = f->health, bad.step = 16;
  send_health(f, &bad);
  expect_rejected(f, &rejected, "step");
  double saved = f->set.state[2][5];
  f->set.state[2][5] = NAN;
  send_health(f, &f->health);
  expect_rejected(f, &rejected, "states[2][5] (M1 eccentricity)");
  f->set.state[2][5] = saved;
  saved = f->set.state[0][1];
  f->set.state[0][1] = -1e-3;
  send_health(f, &f->health);
  expect_rejected(f, &rejected, "states[0][1] (E1 leak_area_m2)");
  f->set.state[0][1] = saved;

  /* an estimate for another system: three gensets */
  rc_system_t other;
  three_gensets(&other);
  const size_t other_bytes = rc_particles_bytes(&other, PARTICLES);
  void *other_mem = malloc(other_bytes);
  rc_particles_t other_set;
  assert_int_equal(rc_particles_init(&other_set, &other, PARTICLES, other_mem, other_bytes),
                   RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, 9);
  assert_int_equal(rc_particles_sample_prior(&other_set, PARTICLES, &other, &rng), RC_OK);
  reconf_health_estimate_t foreign;
  assert_int_equal(rc_message_health_fill(&foreign, &other, &other_set, "trial", 1, 0, 1), RC_OK);
  send_health(f, &foreign);
  expect_rejected(f, &rejected, "another system");
  assert_non_null(strstr(f->in.last_error, "state_dim 5, param_dim 8 where the system has 4, 6"));
  /* our dims, another system's fingerprint (a scenario with one value changed) */
  bad = f->health;
  rc_system_t tweaked = f->scenario.system;
  tweaked.unit[3].motor.rated_power_kw = 30.0;
  bad.system_fingerprint = (int64_t)rc_system_fingerprint(&tweaked);
  send_health(f, &bad);
  expect_rejected(f, &rejected, "another system");
  free(other_mem);

  /* a bad mission update leaves the mission in force */
  reconf_mission_t short_update = {.mission_id = "trial", .total_steps = 3, .speed_count = 3,
                                   .speed_mps = f->scenario.speed_mps};
  assert_int_equal(reconf_mission_t_publish(f->lcm, f->cfg.mission_channel, &short_update), 0);
  pump(f);
  expect_rejected(f, &rejected, "total_steps");

  /* the good estimate is answered, as the in-process planner answers it */
  send_health(f, &f->health);
  assert_int_equal(f->in.decisions, 1);
  assert_true(f->in.last.health_sequence == 1);
  expect_in_process_decision(f, 0, rc_system_standard(&f->scenario.system));

  /* the same sequence again is old */
  send_health(f, &f->health);
  assert_int_equal(f->in.decisions, 1);
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.rejected, rejected + 1);
  assert_non_null(strstr(f->in.last_error, "sequence"));

  free(buf);
  free(huge);
}

static void heartbeat_reports_counts(void **state) {
  fixture_t *f = *state;
  send_mission(f, "trial");
  daemon_heartbeat(f->daemon);
  pump(f);
  assert_true(f->in.statuses >= 1);
  assert_true(f->in.rejected == 0);
}

/* Three gensets through the daemon: the in-process planner's decision,
 * with names and units of this system; the reference's estimate is for
 * another system here. */
static void three_genset_system_goes_through_the_daemon(void **state) {
  (void)state;
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  three_gensets(&scenario.system);
  fixture_t *f = open_fixture(&scenario, 0);
  send_mission(f, "trial");

  rc_scenario_t reference;
  rc_scenario_default(&reference);
  const size_t bytes = rc_particles_bytes(&reference.system, PARTICLES);
  void *mem = malloc(bytes);
  rc_particles_t ref_set;
  assert_int_equal(rc_particles_init(&ref_set, &reference.system, PARTICLES, mem, bytes), RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, 9);
  assert_int_equal(rc_particles_sample_prior(&ref_set, PARTICLES, &reference.system, &rng),
                   RC_OK);
  reconf_health_estimate_t ref_estimate;
  assert_int_equal(
      rc_message_health_fill(&ref_estimate, &reference.system, &ref_set, "trial", 1, 0, 1),
      RC_OK);
  send_health(f, &ref_estimate);
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.rejected, 1);
  assert_int_equal(f->in.decisions, 0);
  assert_non_null(strstr(f->in.last_error, "another system"));
  free(mem);

  send_health(f, &f->health);
  assert_int_equal(f->in.decisions, 1);
  assert_int_equal(f->in.last.unit_count, 5);
  expect_in_process_decision(f, 0, rc_system_standard(&f->scenario.system));
  close_fixture(f);
}

/* M2 in maintenance on steps 5-6 (1-based): the daemon's decision at step
 * 5 is the in-process planner's and runs M2 on neither step. */
static void maintenance_is_respected_through_the_daemon(void **state) {
  (void)state;
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  const int m2 = rc_system_find_unit(&scenario.system, "M2");
  assert_true(m2 >= 0);
  scenario.system.maintenance[m2] = (uint64_t)3 << 4; /* 0-based steps 4 and 5 */
  fixture_t *f = open_fixture(&scenario, 4);
  send_mission(f, "trial");
  send_health(f, &f->health);
  assert_int_equal(f->in.decisions, 1);
  expect_in_process_decision(f, 4, rc_system_standard(&f->scenario.system));
  for (size_t k = 0; k < 2; k++) {
    assert_true(f->in.plan[k] >= 0);
    assert_false(rc_system_runs(&f->scenario.system, (size_t)f->in.plan[k], (size_t)m2));
  }
  assert_int_equal(f->in.unit_on[m2], 0);
  close_fixture(f);
}

/* A deadline that passes before the root's children exist: the daemon
 * answers with the system's fallback for the step, named in the status
 * text (M2 is in maintenance, so not the standard configuration). */
static void fallback_is_the_systems_for_the_step(void **state) {
  (void)state;
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  const int m2 = rc_system_find_unit(&scenario.system, "M2");
  scenario.system.maintenance[m2] = (uint64_t)3 << 4;
  fixture_t *f = open_fixture_with(&scenario, 4, 1e-9);
  send_mission(f, "trial");
  send_health(f, &f->health);
  assert_int_equal(f->in.decisions, 1);
  const int fallback = rc_system_fallback(&f->scenario.system, 4);
  assert_true(fallback >= 0 && fallback != rc_system_standard(&f->scenario.system));
  char name[RC_CONFIGURATION_NAME_MAX], text[RC_CONFIGURATION_NAME_MAX + 32];
  rc_system_configuration_name(&f->scenario.system, (size_t)fallback, name, sizeof name);
  assert_int_equal(f->in.last.status_code, 2);
  assert_int_equal(f->in.last.configuration, fallback);
  assert_string_equal(f->in.name, name);
  assert_int_equal(f->in.last.plan_steps, 1);
  assert_true(f->in.last.predicted_risk < 0.0);
  assert_int_equal(f->in.verdict, RC_OK);
  snprintf(text, sizeof text, "fallback to %s", name);
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.fallbacks, 1);
  assert_non_null(strstr(c.last_error, text));
  close_fixture(f);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(hostile_stream_is_rejected_then_a_good_estimate_is_answered,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(heartbeat_reports_counts, setup, teardown),
      cmocka_unit_test(three_genset_system_goes_through_the_daemon),
      cmocka_unit_test(maintenance_is_respected_through_the_daemon),
      cmocka_unit_test(fallback_is_the_systems_for_the_step),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
