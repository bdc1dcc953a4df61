/* libFuzzer: any bytes through the checked decoder of every message type
 * (reconf/messages.h) and, when one accepts them, through what uses the
 * decoded message: a health estimate read for the known mission "m1" of the
 * default scenario (16 steps), a mission applied on top of it, a decision
 * read for its step, an advice read for its step; and through every topic
 * of reconf-decisions --mcap (topics_to_json: decoding again, the JSON text
 * in a small buffer so that its bound is met, an estimate's quartiles). A
 * crash, a leak or a read outside the bytes fails. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/messages.h"
#include "reconf/reconf.h"
#include "topics_json.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define CAPACITY 64

static rc_scenario_t scenario;
static rc_mission_state_t known;
static rc_particles_t out;

static void setup(void) {
  rc_scenario_default(&scenario);
  reconf_mission_t m = {.timestamp_us = 1, .mission_id = "m1", .total_steps = 16,
                        .first_step = 0, .speed_count = 16, .speed_mps = scenario.speed_mps};
  char why[256];
  if (rc_message_mission_apply(&known, &m, &scenario.vessel, &scenario.system, why,
                               sizeof why) != RC_OK) {
    fprintf(stderr, "fuzz_messages: setup: %s\n", why);
    abort();
  }
  const size_t bytes = rc_particles_bytes(&scenario.system, CAPACITY);
  if (rc_particles_init(&out, &scenario.system, CAPACITY, malloc(bytes), bytes) != RC_OK) {
    abort();
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static int ready;
  if (!ready) {
    setup();
    ready = 1;
  }
  char why[256];
  reconf_health_estimate_t h;
  if (rc_message_health_decode(data, size, CAPACITY, &h, why, sizeof why) == RC_OK) {
    (void)rc_message_health_read(&h, &known, &scenario.system, INT64_MIN, &out, why, sizeof why);
    reconf_health_estimate_t_decode_cleanup(&h);
  }
  reconf_mission_t m;
  if (rc_message_mission_decode(data, size, &m, why, sizeof why) == RC_OK) {
    rc_mission_state_t state = known; /* the next input meets "m1" again */
    (void)rc_message_mission_apply(&state, &m, &scenario.vessel, &scenario.system, why,
                                   sizeof why);
    reconf_mission_t_decode_cleanup(&m);
  }
  reconf_decision_t d;
  if (rc_message_decision_decode(data, size, &d, why, sizeof why) == RC_OK) {
    int configuration = -2;
    const size_t step = d.step >= 0 && d.step < 16 ? (size_t)d.step : 0;
    (void)rc_message_decision_read(&d, &scenario.system, step, &configuration, why, sizeof why);
    reconf_decision_t_decode_cleanup(&d);
  }
  reconf_advice_t a;
  if (rc_message_advice_decode(data, size, &a, why, sizeof why) == RC_OK) {
    double speed[RC_MAX_STEPS];
    size_t steps = 0;
    const size_t step = a.step >= 0 && a.step < 16 ? (size_t)a.step : 0;
    (void)rc_message_advice_read(&a, &scenario.system, step, scenario.speed_mps, speed, &steps,
                                 why, sizeof why);
    reconf_advice_t_decode_cleanup(&a);
  }
  reconf_status_t s;
  if (rc_message_status_decode(data, size, &s, why, sizeof why) == RC_OK) {
    reconf_status_t_decode_cleanup(&s);
  }
  /* 4 KiB of JSON: long messages meet the overflow path */
  static char json[4096];
  static double pairs[2 * CAPACITY];
  topics_scratch_t scratch = {.json = {.b = json, .cap = sizeof json}, .pairs = pairs,
                              .pairs_cap = CAPACITY};
  for (int t = 0; t < TOPIC_COUNT; t++) {
    (void)topics_to_json((topic_t)t, data, size, &scenario.system, &scratch, why, sizeof why);
  }
  return 0;
}
