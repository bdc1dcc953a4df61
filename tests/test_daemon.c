#define _POSIX_C_SOURCE 200809L /* mkdtemp */
/* reconfd's core on LCM's in-process memq:// provider: a stream of
 * malformed and hostile messages (an estimate for another system among
 * them) is rejected one by one with a status saying why, the daemon keeps
 * running, and a good estimate then gets the same decision the in-process
 * planner gives: for the reference vessel, for a three-genset system, and
 * for the reference with a motor in maintenance, whose decisions never run
 * it on those steps; a planner that misses its deadline answers with the
 * system's fallback for the step. */
#include "unit.h"

#include <stdlib.h>
#include <string.h>

#include <stdatomic.h>
#include <unistd.h>

#include "daemon.h"
#include "reconf/messages.h"
#include "reconf/reconf.h"
#include "system_fixture.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

#define PARTICLES 20

/* Three gensets G1, G2 (108 kW), G3 (60 kW) and motors M1, M2
 * (tests/system_fixture.h): 5 states, 8 parameters, 21 configurations. */
static void three_gensets(rc_system_t *sys) {
  fixture_three_gensets(sys);
  assert_int_equal(sys->state_dim, 5);
  assert_int_equal(sys->param_dim, 8);
  assert_int_equal(sys->configurations, 21);
}

typedef struct {
  int decisions;
  reconf_decision_t last; /* scalars only */
  int16_t plan[RC_MAX_STEPS];
  double plan_risk[RC_MAX_STEPS];
  int8_t unit_on[RC_MAX_UNITS];
  char name[RC_CONFIGURATION_NAME_MAX];
  int64_t alternative_visits; /* summed over the decision's alternatives */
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
  in->alternative_visits = 0;
  for (int k = 0; k < msg->alternative_count; k++) {
    in->alternative_visits += msg->alternative_visits[k];
  }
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
static void (*tweak_config)(daemon_config_t *cfg) = NULL;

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
  /* No deadline but the test's own: the daemon's default (5000 ms) could bind
   * under the sanitizers or a busy machine, and the tests compare its
   * decisions with the planner's without one. */
  f->cfg.deadline_ms = 0.0;
  if (deadline_ms > 0.0) {
    f->cfg.iterations = 0;
    f->cfg.deadline_ms = deadline_ms;
  }
  if (tweak_config) {
    tweak_config(&f->cfg);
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

/* The daemon's default deadline is the apps' (RC_DEFAULT_DEADLINE_MS, 5000
 * ms), the deployed configuration's, while the library's default stays
 * without one (docs/deployment.md, "Memory and time"). */
static void the_default_deadline_is_the_apps(void **state) {
  (void)state;
  daemon_config_t cfg;
  daemon_config_default(&cfg);
  assert_true(cfg.deadline_ms == 5000.0);
  assert_true(cfg.deadline_ms == RC_DEFAULT_DEADLINE_MS);
  assert_true(cfg.iterations > 0); /* with the iteration budget: the first to run out */
  rc_planner_config_t pc;
  rc_planner_config_default(&pc, PARTICLES);
  assert_true(pc.deadline_ms == 0.0);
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

/* The scenario's mission, with its speed standard deviations when it has
 * any (docs/demand.md). */
static void send_mission(fixture_t *f, const char *id) {
  double sd[RC_MAX_STEPS];
  rc_scenario_speed_sd(&f->scenario, f->scenario.speed_mps, f->scenario.steps, sd);
  int uncertain = 0;
  for (size_t t = 0; t < f->scenario.steps; t++) {
    uncertain |= sd[t] > 0.0;
  }
  reconf_mission_t m = {.timestamp_us = 1, .mission_id = (char *)(uintptr_t)id,
                        .total_steps = (int32_t)f->scenario.steps, .first_step = 0,
                        .speed_count = (int32_t)f->scenario.steps,
                        .speed_mps = f->scenario.speed_mps,
                        .speed_sd_count = uncertain ? (int32_t)f->scenario.steps : 0,
                        .speed_sd_mps = sd};
  assert_int_equal(reconf_mission_t_publish(f->lcm, f->cfg.mission_channel, &m), 0);
  pump(f);
}

/* Sent now (its time stamp is set to now, so it is fresh). */
static void send_health(fixture_t *f, const reconf_health_estimate_t *h) {
  reconf_health_estimate_t now = *h;
  now.timestamp_us = daemon_now_us();
  assert_int_equal(reconf_health_estimate_t_publish(f->lcm, f->cfg.health_channel, &now), 0);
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
  /* it explains itself: every allowed configuration, the search's visits */
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  assert_int_equal(f->in.last.alternative_count, (int)rc_system_allowed_list(sys, step, allowed));
  assert_true(f->in.alternative_visits > 0 &&
              f->in.alternative_visits <= f->in.last.iterations);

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
  if (f->cfg.demand_model == RC_DEMAND_MODEL_MEAN) { /* uncertain demand, as the daemon plans */
    const rc_mission_t given = mission;
    rc_mission_mean(&mission, &given);
  } else if (rc_mission_uncertain(&mission, step)) {
    rc_mission_draw(&mission, rc_rng_next(&rng), PARTICLES);
  }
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
  expect_rejected(f, &rejected, "mission refused before decoding");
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
  ECC(tweaked.unit[3]).motor.rated_power_kw = 30.0;
  bad.system_fingerprint = (int64_t)rc_system_fingerprint(&tweaked);
  send_health(f, &bad);
  expect_rejected(f, &rejected, "another system");
  free(other_mem);

  /* a bad mission update leaves the mission in force */
  reconf_mission_t short_update = {.mission_id = "trial", .total_steps = 3, .first_step = 1,
                                   .speed_count = 2, .speed_mps = f->scenario.speed_mps};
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

static void plan_the_mean(daemon_config_t *cfg) { cfg->demand_model = RC_DEMAND_MODEL_MEAN; }

/* A mission with uncertain speeds: the daemon's decision is the in-process
 * planner's with the draws keyed from the daemon's generator, or on the mean
 * mission with demand_model mean; the two differ in their predicted risks. */
static void uncertain_demand_goes_through_the_daemon(void **state) {
  (void)state;
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  scenario.speed_sd_fraction = 0.15;
  double risk[2][RC_MAX_STEPS];
  for (int mean = 0; mean < 2; mean++) {
    tweak_config = mean ? plan_the_mean : NULL;
    fixture_t *f = open_fixture(&scenario, 0);
    tweak_config = NULL;
    send_mission(f, "trial");
    send_health(f, &f->health);
    assert_int_equal(f->in.decisions, 1);
    expect_in_process_decision(f, 0, rc_system_standard(&f->scenario.system));
    memcpy(risk[mean], f->in.plan_risk, sizeof risk[mean]);
    close_fixture(f);
  }
  assert_memory_not_equal(risk[0], risk[1], sizeof risk[0]);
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
  assert_int_equal(f->in.last.alternative_count, 0); /* a fallback explains nothing */
  assert_int_equal(f->in.verdict, RC_OK);
  snprintf(text, sizeof text, "fallback to %s", name);
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.fallbacks, 1);
  assert_non_null(strstr(c.last_error, text));
  close_fixture(f);
}


/* ---- sessions, authority, freshness, state ---------------------------- */

static void send_mission_at(fixture_t *f, const char *id, int64_t timestamp_us) {
  reconf_mission_t m = {.timestamp_us = timestamp_us, .mission_id = (char *)(uintptr_t)id,
                        .total_steps = (int32_t)f->scenario.steps, .first_step = 0,
                        .speed_count = (int32_t)f->scenario.steps,
                        .speed_mps = f->scenario.speed_mps};
  assert_int_equal(reconf_mission_t_publish(f->lcm, f->cfg.mission_channel, &m), 0);
  pump(f);
}

static void send_at(fixture_t *f, int64_t sequence, int32_t step) {
  reconf_health_estimate_t h = f->health;
  h.sequence = sequence;
  h.step = step;
  send_health(f, &h);
}

/* Every estimate received is counted once: decisions, superseded, stale or
 * one reason of rejection (nothing queued or planning in inline mode). */
static void expect_counts_add_up(fixture_t *f) {
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  const uint64_t fates = c.decisions + c.superseded + c.stale + c.rejected_malformed +
                         c.rejected_no_mission + c.rejected_wrong_mission +
                         c.rejected_old_sequence + c.rejected_step_backwards +
                         c.rejected_other_system + c.rejected_invalid + (uint64_t)c.queued +
                         (uint64_t)c.planning;
  const uint64_t mission_fates = c.rejected_mission_unauthorized + c.rejected_mission_invalid;
  assert_true(fates <= c.health_received + c.missions_received);
  if (c.rejected != c.rejected_malformed + c.rejected_no_mission + c.rejected_wrong_mission +
                        c.rejected_old_sequence + c.rejected_step_backwards +
                        c.rejected_other_system + c.rejected_invalid + c.stale + mission_fates) {
    print_message("rejected %llu: malformed %llu no_mission %llu wrong %llu old %llu back %llu "
                  "other %llu invalid %llu stale %llu missions %llu; last: %s\n",
                  (unsigned long long)c.rejected, (unsigned long long)c.rejected_malformed,
                  (unsigned long long)c.rejected_no_mission,
                  (unsigned long long)c.rejected_wrong_mission,
                  (unsigned long long)c.rejected_old_sequence,
                  (unsigned long long)c.rejected_step_backwards,
                  (unsigned long long)c.rejected_other_system,
                  (unsigned long long)c.rejected_invalid, (unsigned long long)c.stale,
                  (unsigned long long)mission_fates, c.last_error);
  }
  assert_int_equal(c.rejected, c.rejected_malformed + c.rejected_no_mission +
                                   c.rejected_wrong_mission + c.rejected_old_sequence +
                                   c.rejected_step_backwards + c.rejected_other_system +
                                   c.rejected_invalid + c.stale + mission_fates);
}

static void a_new_mission_starts_a_new_sequence(void **state) {
  fixture_t *f = *state;
  send_mission_at(f, "trial", 100);
  send_at(f, 50, 0);
  assert_int_equal(f->in.decisions, 1);
  send_at(f, 3, 1); /* old in this session */
  assert_int_equal(f->in.decisions, 1);
  assert_non_null(strstr(f->in.last_error, "sequence 3 is not above"));
  /* the same mission again (same id and time stamp): the same session */
  send_mission_at(f, "trial", 100);
  send_at(f, 4, 1);
  assert_int_equal(f->in.decisions, 1);
  /* a second run: the same id, a new mission message: sequences from scratch */
  send_mission_at(f, "trial", 200);
  send_at(f, 1, 0);
  assert_int_equal(f->in.decisions, 2);
  assert_true(f->in.last.health_sequence == 1);
  expect_in_process_decision(f, 0, rc_system_standard(&f->scenario.system));
  /* a spoofed INT64_MAX locks out only until the next mission */
  send_at(f, INT64_MAX, 1);
  send_mission_at(f, "trial", 300);
  send_at(f, 1, 0);
  assert_int_equal(f->in.decisions, 4);
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.rejected_old_sequence, 2);
  expect_counts_add_up(f);
}

static void steps_going_backwards_are_refused(void **state) {
  fixture_t *f = *state;
  send_mission_at(f, "trial", 1);
  send_at(f, 1, 3);
  send_at(f, 2, 3); /* the same step again is fine */
  send_at(f, 3, 2);
  assert_int_equal(f->in.decisions, 2);
  assert_non_null(strstr(f->in.last_error, "step 3 goes back from step 4"));
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.rejected_step_backwards, 1);
}

/* ---- mission advice (docs/advice.md) ---- */

typedef struct {
  int count;
  int verdict; /* rc_message_advice_decode, then rc_message_advice_read */
  char why[256];
  reconf_advice_t last; /* scalars only */
  double speed[RC_MAX_STEPS];
  size_t steps;
  int16_t plan[RC_MAX_STEPS];
} advice_inbox_t;

static const double *advice_current; /* the mission's speeds, for the read */
static const rc_system_t *advice_sys;  /* the daemon's system */

/* Raw bytes, through the checked decoder and the read, as a client would. */
static void on_advice_raw(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  (void)channel;
  advice_inbox_t *in = user;
  reconf_advice_t msg;
  in->count++;
  in->verdict = (int)rc_message_advice_decode(rbuf->data, rbuf->data_size, &msg, in->why,
                                              sizeof in->why);
  if (in->verdict != RC_OK) {
    return;
  }
  in->last = msg;
  in->verdict = (int)rc_message_advice_read(&msg, advice_sys, (size_t)msg.step, advice_current,
                                            in->speed, &in->steps, in->why, sizeof in->why);
  for (int k = 0; k < msg.speed_count && k < RC_MAX_STEPS; k++) {
    in->plan[k] = msg.plan_configuration[k];
  }
  reconf_advice_t_decode_cleanup(&msg);
}

static void advice_on(daemon_config_t *cfg) {
  cfg->min_success = 1.0; /* sought whenever a particle is lost */
  cfg->loss_fraction = 1;
  cfg->loss_value = 0.05;
}

/* An estimate at step 13 of the reference after the standard configuration:
 * a mission often lost. The daemon answers with a decision, then an advice
 * that decodes, reads back for the system and keeps its bound. */
static void the_daemon_publishes_advice_when_success_is_low(void **state) {
  (void)state;
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  tweak_config = advice_on;
  fixture_t *f = open_fixture(&scenario, 13);
  tweak_config = NULL;
  const rc_system_t *sys = &f->scenario.system;
  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&f->scenario, &mission), RC_OK);
  rc_powerchain_t *pc = rc_powerchain_create(sys, PARTICLES);
  assert_non_null(pc);
  for (size_t t = 0; t < 13; t++) {
    assert_int_equal(rc_powerchain_transition(pc, &f->set, &f->set, (size_t)rc_system_standard(sys),
                                              &mission.demand[t]),
                     RC_OK);
  }
  rc_powerchain_destroy(pc);
  advice_inbox_t in = {0};
  advice_current = f->scenario.speed_mps;
  advice_sys = &f->scenario.system;
  lcm_subscription_t *sub = lcm_subscribe(f->lcm, f->cfg.advice_channel, on_advice_raw, &in);
  assert_non_null(sub);
  send_mission(f, "trial");
  send_health(f, &f->health);
  pump(f);
  assert_int_equal(f->in.decisions, 1);
  assert_int_equal(in.count, 1);
  if (in.verdict != RC_OK) {
    fail_msg("the advice does not read back: %s", in.why);
  }
  assert_int_equal(in.last.step, 13);
  assert_true(in.last.success_before < 1.0);
  assert_true(in.last.success >= in.last.success_before);
  assert_true(in.last.lowered_m <= 0.05 * rc_advice_distance_m(&mission, 0, RC_ADVICE_DEFAULT_STEP_S) + 1e-6);
  assert_int_equal(in.steps, f->scenario.steps);
  double lowered = 0.0;
  for (size_t t = 0; t < in.steps; t++) {
    assert_true(in.speed[t] <= f->scenario.speed_mps[t]);
    lowered += (f->scenario.speed_mps[t] - in.speed[t]) * RC_ADVICE_DEFAULT_STEP_S;
  }
  assert_true(fabs(lowered - in.last.lowered_m) < 1e-6);
  for (int k = 0; k < in.last.speed_count; k++) {
    assert_true(in.plan[k] >= 0 && rc_system_allowed(sys, (size_t)in.plan[k], 13 + (size_t)k));
  }
  lcm_unsubscribe(f->lcm, sub);
  close_fixture(f);
}

/* Off by default: the same estimate gets a decision and no advice. */
static void no_advice_is_published_by_default(void **state) {
  fixture_t *f = *state;
  advice_inbox_t in = {0};
  advice_current = f->scenario.speed_mps;
  advice_sys = &f->scenario.system;
  lcm_subscription_t *sub = lcm_subscribe(f->lcm, f->cfg.advice_channel, on_advice_raw, &in);
  send_mission(f, "trial");
  send_health(f, &f->health);
  pump(f);
  assert_int_equal(f->in.decisions, 1);
  assert_int_equal(in.count, 0);
  lcm_unsubscribe(f->lcm, sub);
}

/* The same step planned again (a re-sent estimate) gives the same decision. */
static void a_resent_step_gets_the_same_decision(void **state) {
  fixture_t *f = *state;
  send_mission_at(f, "trial", 1);
  send_at(f, 1, 0);
  assert_int_equal(f->in.decisions, 1);
  const reconf_decision_t first = f->in.last;
  int16_t plan[RC_MAX_STEPS];
  memcpy(plan, f->in.plan, sizeof plan);
  send_at(f, 2, 0);
  assert_int_equal(f->in.decisions, 2);
  assert_int_equal(f->in.last.configuration, first.configuration);
  assert_memory_equal(plan, f->in.plan, sizeof(int16_t) * (size_t)first.plan_steps);
  expect_in_process_decision(f, 0, rc_system_standard(&f->scenario.system));
}

static void stale_estimates_are_refused(void **state) {
  fixture_t *f = *state;
  send_mission_at(f, "trial", 1);
  reconf_health_estimate_t h = f->health;
  h.timestamp_us = daemon_now_us() - 5000000; /* 5 s old, the limit is 1 s */
  assert_int_equal(reconf_health_estimate_t_publish(f->lcm, f->cfg.health_channel, &h), 0);
  pump(f);
  assert_non_null(strstr(f->in.last_error, "stale"));
  h.sequence = 2;
  h.timestamp_us = daemon_now_us() + 5000000; /* from the future */
  assert_int_equal(reconf_health_estimate_t_publish(f->lcm, f->cfg.health_channel, &h), 0);
  pump(f);
  assert_non_null(strstr(f->in.last_error, "after now"));
  assert_int_equal(f->in.decisions, 0);
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.stale, 2);
  send_at(f, 3, 0); /* a fresh one is planned: stale ones did not move the sequence */
  assert_int_equal(f->in.decisions, 1);
  expect_counts_add_up(f);
}

static void pin_trial(daemon_config_t *cfg) { cfg->mission_id = "trial"; }

static void only_the_configured_mission_is_taken(void **state) {
  (void)state;
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  tweak_config = pin_trial;
  fixture_t *f = open_fixture(&scenario, 0);
  tweak_config = NULL;
  send_mission_at(f, "intruder", 1);
  assert_non_null(strstr(f->in.last_error, "mission 'intruder' refused"));
  assert_non_null(strstr(f->in.last_error, "--mission-id"));
  send_at(f, 1, 0);
  assert_non_null(strstr(f->in.last_error, "no mission known"));
  send_mission_at(f, "trial", 2);
  send_mission_at(f, "intruder", 3); /* cannot replace it */
  send_at(f, 2, 0);
  assert_int_equal(f->in.decisions, 1);
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.rejected_mission_unauthorized, 2);
  assert_int_equal(c.rejected_no_mission, 1);
  expect_counts_add_up(f);
  close_fixture(f);
}

static char state_dir[64];

static void use_state_dir(daemon_config_t *cfg) { cfg->state_dir = state_dir; }

static void write_text(const char *path, const char *text) {
  FILE *fp = fopen(path, "w");
  assert_non_null(fp);
  fputs(text, fp);
  assert_int_equal(fclose(fp), 0);
}

/* Write `text` as the state file at `path` and start a daemon on it: it
 * must restore the mission when `restored`, else ignore the file. */
static void expect_restore(const rc_scenario_t *scenario, const char *path, const char *text,
                           int restored, const char *what, size_t i) {
  write_text(path, text);
  fixture_t *f = open_fixture(scenario, 0);
  const char *note = daemon_state_note(f->daemon);
  if ((strstr(note, "restored mission") != NULL) != (restored != 0)) {
    fail_msg("%s %zu: %s", what, i, note);
  }
  close_fixture(f);
}

/* The state file at `path` (a known mission's: no speed_sds line) with a
 * speed_sds line after its speeds: one of 0 per step is restored (the
 * mission as known), a short, negative, non-finite or line-crossing one
 * makes reconfd ignore the file; likewise the sea_states lines (a count
 * out of range, too few values, a factor the mission refuses, the lines out
 * of order). The valid file is put back. */
static void check_uncertain_demand_lines(const rc_scenario_t *scenario, const char *path) {
  static char valid[8192], text[8400];
  unit_read_text(path, valid, sizeof valid);
  assert_null(strstr(valid, "speed_sds"));
  const char *speeds = strstr(valid, "\nspeeds ");
  assert_non_null(speeds);
  const char *eol = strchr(speeds + 1, '\n');
  assert_non_null(eol);
  const int head = (int)(eol - valid) + 1;
  /* each line: its first value, then the others 0 up to `values` */
  const struct {
    const char *first;
    int values;
  } lines[] = {{"0x0p+0", 16}, {"0x0p+0", 1}, {"-0x1p-1", 16}, {"nan", 16}, {"\n0x0p+0", 16}};
  for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++) {
    int n = snprintf(text, sizeof text, "%.*sspeed_sds %s", head, valid, lines[i].first);
    for (int t = 1; t < lines[i].values; t++) {
      n += snprintf(text + n, sizeof text - (size_t)n, " 0x0p+0");
    }
    snprintf(text + n, sizeof text - (size_t)n, "\n%s", valid + head);
    expect_restore(scenario, path, text, i == 0, "speed_sds line", i);
  }
  /* sea states: restored when whole and valid, else the file is ignored */
  const char *sea[] = {
      "sea_states 1\nsea_state_weights 0x1p+0\nsea_state_speed_factors 0x1.0cp+0\n",
      "sea_states 9\nsea_state_weights 0x1p+0\nsea_state_speed_factors 0x1p+0\n",
      "sea_states 2\nsea_state_weights 0x1p+0\nsea_state_speed_factors 0x1p+0 0x1p+0\n",
      "sea_states 1\nsea_state_weights 0x1p+0\nsea_state_speed_factors 0x0p+0\n",
      "sea_states 1\nsea_state_speed_factors 0x1p+0\nsea_state_weights 0x1p+0\n",
  };
  for (size_t i = 0; i < sizeof sea / sizeof sea[0]; i++) {
    snprintf(text, sizeof text, "%.*s%s%s", head, valid, sea[i], valid + head);
    expect_restore(scenario, path, text, i == 0, "sea_states lines", i);
  }
  write_text(path, valid);
}

/* A daemon restarted on its state directory goes on where it stopped: the
 * mission known, the sequence kept, and the next decision the one a daemon
 * that never stopped makes. A broken or foreign state is ignored, saying
 * why. */
static void state_survives_a_restart(void **state) {
  (void)state;
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  /* undisturbed: steps 0, 1, 2 */
  fixture_t *u = open_fixture(&scenario, 0);
  send_mission_at(u, "trial", 7);
  int undisturbed[3];
  for (int t = 0; t < 3; t++) {
    send_at(u, t + 1, t);
    assert_int_equal(u->in.decisions, t + 1);
    undisturbed[t] = u->in.last.configuration;
  }
  close_fixture(u);

  snprintf(state_dir, sizeof state_dir, "/tmp/reconf-state-XXXXXX");
  assert_non_null(mkdtemp(state_dir));
  tweak_config = use_state_dir;
  fixture_t *f = open_fixture(&scenario, 0);
  assert_non_null(strstr(daemon_state_note(f->daemon), "no state yet"));
  send_mission_at(f, "trial", 7);
  send_at(f, 1, 0);
  assert_int_equal(f->in.last.configuration, undisturbed[0]);
  close_fixture(f);

  f = open_fixture(&scenario, 0); /* a restart */
  if (strstr(daemon_state_note(f->daemon), "restored mission 'trial'") == NULL) {
    fail_msg("note: %s", daemon_state_note(f->daemon));
  }
  daemon_heartbeat(f->daemon);
  pump(f);
  send_at(f, 1, 1); /* an old sequence is still old */
  assert_int_equal(f->in.decisions, 0);
  send_at(f, 2, 1);
  assert_int_equal(f->in.decisions, 1);
  assert_int_equal(f->in.last.configuration, undisturbed[1]);
  close_fixture(f);

  /* killed after the state was written but before step 2's decision went
   * out: the re-sent estimate of that step gets the same decision */
  f = open_fixture(&scenario, 0);
  send_at(f, 3, 1);
  assert_int_equal(f->in.last.configuration, undisturbed[1]);
  send_at(f, 4, 2);
  assert_int_equal(f->in.last.configuration, undisturbed[2]);
  close_fixture(f);

  char path[128];
  snprintf(path, sizeof path, "%s/reconfd.state", state_dir);
  check_uncertain_demand_lines(&scenario, path);
  const char *broken[] = {
      "garbage\n",
      "reconfd-state 1\nfingerprint 0000000000000001\n",
      "",
  };
  for (size_t i = 0; i < sizeof broken / sizeof broken[0]; i++) {
    write_text(path, broken[i]);
    f = open_fixture(&scenario, 0);
    if (strstr(daemon_state_note(f->daemon), "ignored") == NULL) {
      fail_msg("state '%s' not ignored: %s", broken[i], daemon_state_note(f->daemon));
    }
    send_at(f, 1, 0);
    assert_non_null(strstr(f->in.last_error, "no mission known"));
    close_fixture(f);
  }
  unlink(path);
  tweak_config = NULL;
  rmdir(state_dir);
}

/* ---- background mode -------------------------------------------------- */

static atomic_int stop_flag;

static void background_long(daemon_config_t *cfg) {
  cfg->background = 1;
  cfg->iterations = 0;
  cfg->deadline_ms = 1500;
  cfg->max_age_ms = 0;
  cfg->stop = &stop_flag;
}

/* The same with a deadline of ten minutes: only a stop request ends a plan. */
static void background_endless(daemon_config_t *cfg) {
  background_long(cfg);
  cfg->deadline_ms = 600000;
}

static double now_s(void) { return rc_clock_now_s(NULL); }

static void pump_for(fixture_t *f, double seconds) {
  const double end = now_s() + seconds;
  while (now_s() < end) {
    lcm_handle_timeout(f->lcm, 10);
  }
}

/* Handles messages until done(f, want); the wait is a safety net of
 * minutes, never a budget: what is checked is that it comes. */
static void pump_until(fixture_t *f, int (*done)(fixture_t *, int), int want) {
  const double end = now_s() + 300.0;
  while (!done(f, want) && now_s() < end) {
    lcm_handle_timeout(f->lcm, 10);
  }
  assert_true(done(f, want));
}

static int decisions_seen(fixture_t *f, int want) { return f->in.decisions >= want; }

static int plans_running(fixture_t *f, int want) {
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  return c.planning == want;
}

/* A daemon in background mode with the settings `tweak` makes, the
 * reference's mission accepted. */
static fixture_t *open_background(void (*tweak)(daemon_config_t *cfg)) {
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  atomic_store(&stop_flag, 0);
  tweak_config = tweak;
  fixture_t *f = open_fixture(&scenario, 0);
  tweak_config = NULL;
  send_mission_at(f, "trial", 1);
  pump_for(f, 0.05);
  return f;
}

/* Latest wins: while a 1.5 s plan runs, four more estimates come; three
 * are superseded, the last is planned; the heartbeat keeps beating during
 * the plans (a thread of its own). Each plan has a deadline alone, so it
 * runs 1.5 s whatever the machine's speed; the estimates arrive within
 * microseconds of each other, long before the first plan ends. */
static void background_queue_and_heartbeat(void **state) {
  (void)state;
  fixture_t *f = open_background(background_long);
  const int before = f->in.statuses;
  const double start = now_s();
  for (int k = 1; k <= 5; k++) {
    send_at(f, k, 0);
  }
  pump_until(f, decisions_seen, 2);
  const double planned_s = now_s() - start;
  assert_true(planned_s >= 3.0); /* two plans of 1.5 s, one after the other */
  /* 1 Hz: at least one status a full 1.5 s of planning */
  assert_true(f->in.statuses - before >= (int)(planned_s / 1.5));
  assert_int_equal(daemon_wait_idle(f->daemon, 300000), 0);
  pump_for(f, 0.05);
  daemon_counts_t c;
  daemon_counts(f->daemon, &c);
  assert_int_equal(c.health_received, 5);
  assert_int_equal(c.decisions, 2);
  assert_int_equal(c.superseded, 3);
  assert_int_equal(f->in.decisions, 2);
  assert_true(f->in.last.health_sequence == 5);
  expect_counts_add_up(f);
  close_fixture(f);
}

/* A stop request during a plan whose deadline (ten minutes) cannot end it
 * within the test: the plan stops at once and answers with a fallback
 * (status 3) for its step. The time it took is printed, not judged. */
static void background_stop_ends_a_plan_with_a_fallback(void **state) {
  (void)state;
  fixture_t *f = open_background(background_endless);
  send_at(f, 1, 1);
  pump_until(f, plans_running, 1);
  const double t0 = now_s();
  atomic_store(&stop_flag, 1);
  pump_until(f, decisions_seen, 1);
  print_message("the stopped plan answered %.1f ms after the stop request\n",
                (now_s() - t0) * 1000.0);
  assert_int_equal(f->in.last.status_code, 3);
  assert_int_equal(f->in.last.configuration, rc_system_fallback(&f->scenario.system, 1));
  close_fixture(f);
}

/* ---- the flood client (tests/cli/daemon_flood.sh) ------------------------
 * test_daemon --flood URL RATE SECONDS MAX_AGE_MS: send a mission, then
 * RATE valid estimates a second for SECONDS (steps forward through the
 * mission), read every decision and the daemon's last status, and check
 * that the status counts every estimate sent exactly once and that every
 * decision answers an estimate younger than the age limit plus the longest
 * plan. Prints the figures; exit 0 when they hold. */

typedef struct {
  int64_t *sent_us; /* time stamp of each sequence */
  int64_t sent;
  int64_t decisions;
  double max_age_ms, max_plan_ms;
  int statuses;
  reconf_status_t last; /* scalars */
} flood_t;

static void flood_decision(const lcm_recv_buf_t *rbuf, const char *channel,
                           const reconf_decision_t *msg, void *user) {
  (void)rbuf, (void)channel;
  flood_t *fl = user;
  if (msg->health_sequence < 1 || msg->health_sequence > fl->sent) {
    return;
  }
  fl->decisions++;
  const double age = (double)(msg->timestamp_us - fl->sent_us[msg->health_sequence]) / 1000.0;
  fl->max_age_ms = age > fl->max_age_ms ? age : fl->max_age_ms;
  fl->max_plan_ms = msg->decision_s * 1000.0 > fl->max_plan_ms ? msg->decision_s * 1000.0
                                                               : fl->max_plan_ms;
}

static void flood_status(const lcm_recv_buf_t *rbuf, const char *channel,
                         const reconf_status_t *msg, void *user) {
  (void)rbuf, (void)channel;
  flood_t *fl = user;
  fl->statuses++;
  fl->last = *msg;
  fl->last.mission_id = NULL;
  fl->last.last_error = NULL;
}

static int flood_main(int argc, char **argv) {
  if (argc != 6 || strcmp(argv[1], "--flood") != 0) {
    fprintf(stderr, "usage: test_daemon --flood URL RATE SECONDS MAX_AGE_MS\n");
    return 2;
  }
  const double rate = atof(argv[3]), seconds = atof(argv[4]), max_age_ms = atof(argv[5]);
  const int64_t total = (int64_t)(rate * seconds);
  if (!(rate > 0 && rate <= 100000 && seconds > 0 && seconds <= 600 && total >= 1)) {
    fprintf(stderr, "test_daemon --flood: bad rate or duration\n");
    return 2;
  }
  lcm_t *lcm = lcm_create(argv[2]);
  if (lcm == NULL) {
    fprintf(stderr, "test_daemon --flood: cannot open %s\n", argv[2]);
    return 1;
  }
  flood_t fl = {.sent_us = calloc((size_t)total + 1, sizeof(int64_t))};
  daemon_config_t cfg;
  daemon_config_default(&cfg);
  reconf_decision_t_subscription_t *ds =
      reconf_decision_t_subscribe(lcm, cfg.decision_channel, flood_decision, &fl);
  reconf_status_t_subscription_t *ss =
      reconf_status_t_subscribe(lcm, cfg.status_channel, flood_status, &fl);
  reconf_decision_t_subscription_set_queue_capacity(ds, 100000);
  const double wait_end = now_s() + 10.0;
  while (fl.statuses == 0 && now_s() < wait_end) {
    lcm_handle_timeout(lcm, 50);
  }
  if (fl.statuses == 0) {
    fprintf(stderr, "test_daemon --flood: no heartbeat\n");
    return 1;
  }
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  const rc_system_t *sys = &scenario.system;
  const size_t n = 100;
  const size_t bytes = rc_particles_bytes(sys, n);
  void *mem = malloc(bytes);
  rc_particles_t set;
  rc_rng_t rng;
  rc_rng_seed(&rng, 9);
  if (rc_particles_init(&set, sys, n, mem, bytes) != RC_OK ||
      rc_particles_sample_prior(&set, n, sys, &rng) != RC_OK) {
    return 1;
  }
  reconf_mission_t m = {.timestamp_us = daemon_now_us(), .mission_id = "flood",
                        .total_steps = (int32_t)scenario.steps, .first_step = 0,
                        .speed_count = (int32_t)scenario.steps, .speed_mps = scenario.speed_mps};
  reconf_mission_t_publish(lcm, cfg.mission_channel, &m);
  const double settle = now_s() + 0.3;
  while (now_s() < settle) {
    lcm_handle_timeout(lcm, 20);
  }
  const reconf_status_t before = fl.last;
  const double start = now_s();
  for (int64_t i = 0; i < total; i++) {
    const double at = start + (double)i / rate;
    for (double t = now_s(); t < at; t = now_s()) {
      lcm_handle_timeout(lcm, (int)((at - t) * 1000.0));
    }
    reconf_health_estimate_t h;
    const int32_t step = (int32_t)(i * (int64_t)scenario.steps / total);
    fl.sent_us[i + 1] = daemon_now_us();
    rc_message_health_fill(&h, sys, &set, "flood", i + 1, step, fl.sent_us[i + 1]);
    reconf_health_estimate_t_publish(lcm, cfg.health_channel, &h);
    fl.sent = i + 1;
  }
  const double sent_s = now_s() - start;
  const double drain = now_s() + 3.0;
  while (now_s() < drain) {
    lcm_handle_timeout(lcm, 20);
  }
  const reconf_status_t *s = &fl.last;
  const int64_t received = s->health_received - before.health_received;
  const int64_t rejected = (s->rejected_malformed - before.rejected_malformed) +
                           (s->rejected_no_mission - before.rejected_no_mission) +
                           (s->rejected_wrong_mission - before.rejected_wrong_mission) +
                           (s->rejected_old_sequence - before.rejected_old_sequence) +
                           (s->rejected_step_backwards - before.rejected_step_backwards) +
                           (s->rejected_other_system - before.rejected_other_system) +
                           (s->rejected_invalid - before.rejected_invalid);
  const int64_t stale = s->stale - before.stale, superseded = s->superseded - before.superseded;
  const int64_t decisions = s->decisions - before.decisions;
  const int64_t missing = s->missing - before.missing;
  const int64_t fates = decisions + superseded + stale + rejected + s->queued + s->planning;
  printf("sent %lld in %.1f s (%.0f/s); daemon: received %lld = %lld decisions + %lld "
         "superseded + %lld stale + %lld rejected + %d queued + %d planning (sum %lld); "
         "decisions seen %lld; oldest estimate answered %.1f ms; longest plan %.1f ms; "
         "daemon max latency %.1f ms, max estimate age %.1f ms, fallbacks %lld\n",
         (long long)total, sent_s, (double)total / sent_s, (long long)received,
         (long long)decisions, (long long)superseded, (long long)stale, (long long)rejected,
         s->queued, s->planning, (long long)fates, (long long)fl.decisions, fl.max_age_ms,
         fl.max_plan_ms, s->max_latency_ms, s->max_estimate_age_ms,
         (long long)(s->fallbacks - before.fallbacks));
  int ok = 1;
  /* What the daemon received it counts exactly once; what UDP lost below it
   * (the socket's receive buffer) it counts as missing, from the gaps in the
   * sequences: only a loss after the last estimate received escapes it. */
  const int64_t tail = total - received - missing;
  if (fates != received || received > total || tail < 0 || tail > total / 100) {
    fprintf(stderr,
            "FAIL: the counters do not add up (sent %lld, received %lld, fates %lld, missing "
            "%lld)\n",
            (long long)total, (long long)received, (long long)fates, (long long)missing);
    ok = 0;
  }
  printf("lost in transport: %lld, of which the daemon counted %lld as missing (sequence gaps) "
         "and %lld fell after the last one received\n",
         (long long)(total - received), (long long)missing, (long long)tail);
  if (fl.decisions != decisions || decisions < 1) {
    fprintf(stderr, "FAIL: %lld decisions seen, the daemon counts %lld\n",
            (long long)fl.decisions, (long long)decisions);
    ok = 0;
  }
  /* Estimates past the limit are refused when taken up, so an answer is at
   * most the limit plus its plan plus the transport old; the transport is
   * given a safety net of 5 s, since a loaded machine delays it
   * (docs/testing.md, "Time in tests"). */
  if (max_age_ms > 0 && fl.max_age_ms > max_age_ms + fl.max_plan_ms + 5000.0) {
    fprintf(stderr, "FAIL: a decision answered an estimate %.1f ms old (limit %.0f + plan %.1f)\n",
            fl.max_age_ms, max_age_ms, fl.max_plan_ms);
    ok = 0;
  }
  reconf_decision_t_unsubscribe(lcm, ds);
  reconf_status_t_unsubscribe(lcm, ss);
  lcm_destroy(lcm);
  free(mem);
  free(fl.sent_us);
  return ok ? 0 : 1;
}

/* ---- the busy watcher (tests/cli/daemon_sigterm.sh) -----------------------
 * test_daemon --wait-busy URL SECONDS: exit 0 at the first status saying
 * reconfd is planning, 1 when none came within SECONDS (a safety net), so
 * that a script signals the daemon while it plans, on a machine of any
 * speed, instead of after a guessed sleep. */

static void busy_status(const lcm_recv_buf_t *rbuf, const char *channel,
                        const reconf_status_t *msg, void *user) {
  (void)rbuf, (void)channel;
  *(int *)user |= msg->planning != 0;
}

static int wait_busy_main(int argc, char **argv) {
  const double seconds = argc == 4 ? atof(argv[3]) : 0.0;
  if (!(seconds > 0.0 && seconds <= 3600.0)) {
    fprintf(stderr, "usage: test_daemon --wait-busy URL SECONDS (0 < SECONDS <= 3600)\n");
    return 2;
  }
  lcm_t *lcm = lcm_create(argv[2]);
  if (lcm == NULL) {
    fprintf(stderr, "test_daemon --wait-busy: cannot open %s\n", argv[2]);
    return 1;
  }
  daemon_config_t cfg;
  daemon_config_default(&cfg);
  int busy = 0;
  reconf_status_t_subscription_t *sub =
      reconf_status_t_subscribe(lcm, cfg.status_channel, busy_status, &busy);
  const double end = now_s() + seconds;
  while (!busy && now_s() < end) {
    lcm_handle_timeout(lcm, 50);
  }
  reconf_status_t_unsubscribe(lcm, sub);
  lcm_destroy(lcm);
  if (!busy) {
    fprintf(stderr, "test_daemon --wait-busy: no status saying reconfd plans within %g s\n",
            seconds);
  }
  return busy ? 0 : 1;
}

int main(int argc, char **argv) {
  if (argc > 1 && strcmp(argv[1], "--wait-busy") == 0) {
    return wait_busy_main(argc, argv);
  }
  if (argc > 1) {
    return flood_main(argc, argv);
  }
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_default_deadline_is_the_apps),
      cmocka_unit_test_setup_teardown(hostile_stream_is_rejected_then_a_good_estimate_is_answered,
                                      setup, teardown),
      cmocka_unit_test_setup_teardown(heartbeat_reports_counts, setup, teardown),
      cmocka_unit_test(three_genset_system_goes_through_the_daemon),
      cmocka_unit_test(maintenance_is_respected_through_the_daemon),
      cmocka_unit_test(uncertain_demand_goes_through_the_daemon),
      cmocka_unit_test(fallback_is_the_systems_for_the_step),
      cmocka_unit_test_setup_teardown(a_new_mission_starts_a_new_sequence, setup, teardown),
      cmocka_unit_test_setup_teardown(steps_going_backwards_are_refused, setup, teardown),
      cmocka_unit_test_setup_teardown(a_resent_step_gets_the_same_decision, setup, teardown),
      cmocka_unit_test_setup_teardown(stale_estimates_are_refused, setup, teardown),
      cmocka_unit_test(the_daemon_publishes_advice_when_success_is_low),
      cmocka_unit_test_setup_teardown(no_advice_is_published_by_default, setup, teardown),
      cmocka_unit_test(only_the_configured_mission_is_taken),
      cmocka_unit_test(state_survives_a_restart),
      cmocka_unit_test(background_queue_and_heartbeat),
      cmocka_unit_test(background_stop_ends_a_plan_with_a_fallback),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
