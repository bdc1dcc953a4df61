/* libFuzzer: reconfd's whole handling path (apps/daemon.c) in-process on
 * LCM's memq://. The first byte picks the channel (even: health estimates,
 * odd: missions), the rest is the packet as it would arrive. The daemon
 * lives across inputs (as on the vehicle) for the default scenario, with
 * the mission "m1" sent at start, so an estimate for it with this system's
 * fingerprint is planned (few particles and iterations). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/lcm.h>

#include "daemon.h"
#include "reconf/messages.h"
#include "reconf/reconf.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static lcm_t *lcm;
static daemon_t *daemon;
static daemon_config_t cfg;
static rc_scenario_t scenario;

static void pump(void) {
  for (int i = 0; i < 1000 && lcm_handle_timeout(lcm, 0) > 0; i++) {
  }
}

static void setup(void) {
  rc_scenario_default(&scenario);
  lcm = lcm_create("memq://");
  if (lcm == NULL) {
    abort();
  }
  daemon_config_default(&cfg);
  cfg.particles = 8;
  cfg.max_particles = 64;
  cfg.iterations = 20;
  cfg.memory_mib = 4;
  char why[256];
  daemon = daemon_open(lcm, &cfg, &scenario, why, sizeof why);
  if (daemon == NULL) {
    fprintf(stderr, "fuzz_daemon: daemon_open: %s\n", why);
    abort();
  }
  reconf_mission_t m = {.timestamp_us = 1, .mission_id = "m1", .total_steps = 16,
                        .first_step = 0, .speed_count = 16, .speed_mps = scenario.speed_mps};
  reconf_mission_t_publish(lcm, cfg.mission_channel, &m);
  pump();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (daemon == NULL) {
    setup();
  }
  if (size < 1) {
    return 0;
  }
  const char *channel = data[0] % 2 == 0 ? cfg.health_channel : cfg.mission_channel;
  lcm_publish(lcm, channel, data + 1, (unsigned)(size - 1));
  pump();
  if (data[0] == 0xff) {
    daemon_heartbeat(daemon);
    pump();
  }
  return 0;
}
