/* reconfd's core on LCM's in-process memq:// provider: a stream of
 * malformed and hostile messages is rejected one by one with a status saying
 * why, the daemon keeps running, and a good estimate then gets the same
 * decision the in-process planner gives. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "daemon.h"
#include "reconf/reconf.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

#define PARTICLES 20

typedef struct {
  int decisions;
  reconf_decision_t last; /* scalars only */
  int8_t plan_engines[RC_MAX_STEPS];
  int8_t plan_motors[RC_MAX_STEPS];
  int statuses;
  int64_t rejected;
  char last_error[200];
} inbox_t;

static void on_decision(const lcm_recv_buf_t *rbuf, const char *channel,
                        const reconf_decision_t *msg, void *user) {
  (void)rbuf, (void)channel;
  inbox_t *in = user;
  in->decisions++;
  in->last = *msg;
  for (int k = 0; k < msg->plan_steps && k < RC_MAX_STEPS; k++) {
    in->plan_engines[k] = msg->plan_engines[k];
    in->plan_motors[k] = msg->plan_motors[k];
  }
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
  /* a good estimate */
  double arrays[10][PARTICLES];
  void *set_mem;
  rc_particles_t set;
  reconf_health_estimate_t health;
} fixture_t;

static void pump(fixture_t *f) {
  for (int i = 0; i < 100 && lcm_handle_timeout(f->lcm, 20) > 0; i++) {
  }
}

static int setup(void **state) {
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
  rc_scenario_default(&f->scenario);
  char why[200];
  f->daemon = daemon_open(f->lcm, &f->cfg, &f->scenario, why, sizeof why);
  assert_non_null(f->daemon);
  f->decision_sub =
      reconf_decision_t_subscribe(f->lcm, f->cfg.decision_channel, on_decision, &f->in);
  f->status_sub = reconf_status_t_subscribe(f->lcm, f->cfg.status_channel, on_status, &f->in);
  assert_non_null(f->decision_sub);
  assert_non_null(f->status_sub);
  /* the estimate: prior particles at the start of the mission */
  f->set_mem = malloc(rc_particles_bytes(PARTICLES));
  assert_int_equal(rc_particles_init(&f->set, PARTICLES, f->set_mem, rc_particles_bytes(PARTICLES)),
                   RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, 9);
  assert_int_equal(rc_particles_sample_prior(&f->set, PARTICLES, f->scenario.initial_state,
                                             &f->scenario.priors, &rng),
                   RC_OK);
  reconf_health_estimate_t *h = &f->health;
  h->mission_id = "trial";
  h->step = 0;
  h->sequence = 1;
  h->particle_count = PARTICLES;
  double **fields[10] = {&h->leak_area_1_m2, &h->leak_area_2_m2, &h->eccentricity_1,
                         &h->eccentricity_2, &h->c_p_1,          &h->c_n_1,
                         &h->c_p_2,          &h->c_n_2,          &h->alpha_1,
                         &h->alpha_2};
  const double *src[10] = {f->set.state[RC_L1], f->set.state[RC_L2], f->set.state[RC_E1],
                           f->set.state[RC_E2], f->set.param[RC_CP1], f->set.param[RC_CN1],
                           f->set.param[RC_CP2], f->set.param[RC_CN2], f->set.param[RC_ALPHA1],
                           f->set.param[RC_ALPHA2]};
  for (int a = 0; a < 10; a++) {
    memcpy(f->arrays[a], src[a], PARTICLES * sizeof(double));
    *fields[a] = f->arrays[a];
  }
  *state = f;
  return 0;
}

static int teardown(void **state) {
  fixture_t *f = *state;
  daemon_close(f->daemon);
  reconf_decision_t_unsubscribe(f->lcm, f->decision_sub);
  reconf_status_t_unsubscribe(f->lcm, f->status_sub);
  lcm_destroy(f->lcm);
  free(f->set_mem);
  free(f);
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
  expect_rejected(f, &rejected, "health estimate");
  send_raw(f, f->cfg.mission_channel, junk, sizeof junk);
  expect_rejected(f, &rejected, "mission: cannot decode");
  send_raw(f, f->cfg.health_channel, junk, 3); /* shorter than any header */
  expect_rejected(f, &rejected, "health estimate");

  /* a good estimate, truncated */
  const int size = reconf_health_estimate_t_encoded_size(&f->health);
  unsigned char *buf = malloc((size_t)size);
  assert_int_equal(reconf_health_estimate_t_encode(buf, 0, size, &f->health), size);
  send_raw(f, f->cfg.health_channel, buf, size - 9);
  expect_rejected(f, &rejected, "cannot decode");
  /* a huge particle count patched into otherwise good bytes */
  unsigned char *huge = malloc((size_t)size);
  memcpy(huge, buf, (size_t)size);
  const size_t count_at = 24 + 4 + strlen("trial") + 1 + 4;
  huge[count_at] = 0x7f, huge[count_at + 1] = 0xff, huge[count_at + 2] = 0xff;
  send_raw(f, f->cfg.health_channel, huge, size);
  expect_rejected(f, &rejected, "particle_count");
  /* a mission message on the health channel (wrong fingerprint) */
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
  bad = f->health, bad.particle_count = 0;
  send_health(f, &bad);
  expect_rejected(f, &rejected, "particle_count");
  double saved = f->arrays[2][5];
  f->arrays[2][5] = NAN;
  send_health(f, &f->health);
  expect_rejected(f, &rejected, "eccentricity_1[5]");
  f->arrays[2][5] = saved;
  saved = f->arrays[0][1];
  f->arrays[0][1] = -1e-3;
  send_health(f, &f->health);
  expect_rejected(f, &rejected, "leak_area_1_m2[1]");
  f->arrays[0][1] = saved;
  /* a bad mission update leaves the mission in force */
  reconf_mission_t short_update = {.mission_id = "trial", .total_steps = 3, .speed_count = 3,
                                   .speed_mps = f->scenario.speed_mps};
  assert_int_equal(reconf_mission_t_publish(f->lcm, f->cfg.mission_channel, &short_update), 0);
  pump(f);
  expect_rejected(f, &rejected, "total_steps");

  /* the good estimate is answered, as the in-process planner answers it */
  send_health(f, &f->health);
  assert_int_equal(f->in.decisions, 1);
  assert_int_equal(f->in.last.status_code, 0);
  assert_true(f->in.last.health_sequence == 1);
  assert_int_equal(f->in.last.step, 0);
  assert_int_equal(f->in.last.plan_steps, 16);

  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&f->scenario, &mission), RC_OK);
  rc_propulsion_t *tree = rc_propulsion_create(&f->scenario.propulsion, PARTICLES);
  rc_propulsion_t *roll = rc_propulsion_create(&f->scenario.propulsion, PARTICLES);
  rc_propulsion_set_integrator(roll, RC_INTEGRATOR_RK4, 4);
  rc_planner_config_t pc;
  rc_planner_config_default(&pc, PARTICLES);
  pc.iterations = f->cfg.iterations;
  const size_t bytes = (size_t)(f->cfg.memory_mib * 1024 * 1024);
  void *arena = malloc(bytes);
  rc_planner_t *p = rc_planner_create(&pc, tree, roll, arena, bytes, NULL);
  assert_non_null(p);
  static rc_plan_t plan;
  rc_rng_t rng;
  rc_rng_seed(&rng, f->cfg.seed);
  assert_int_equal(
      rc_planner_plan(p, &f->set, &mission, 0, rc_configuration_standard(), &rng, &plan), RC_OK);
  assert_int_equal(f->in.last.engines, (int)plan.chosen.engines);
  assert_int_equal(f->in.last.motors, (int)plan.chosen.motors);
  for (size_t k = 0; k < plan.steps; k++) {
    assert_int_equal(f->in.plan_engines[k], (int)plan.plan[k].engines);
    assert_int_equal(f->in.plan_motors[k], (int)plan.plan[k].motors);
  }

  /* the same sequence again is old */
  send_health(f, &f->health);
  assert_int_equal(f->in.decisions, 1);
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.rejected, rejected + 1);
  assert_non_null(strstr(f->in.last_error, "sequence"));

  free(arena);
  rc_propulsion_destroy(tree);
  rc_propulsion_destroy(roll);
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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(hostile_stream_is_rejected_then_a_good_estimate_is_answered,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(heartbeat_reports_counts, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
