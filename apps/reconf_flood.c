/* reconf-flood: sends a bounded number of hostile packets to reconfd's
 * input channels and watches its heartbeat (for tests/cli/hostile_packets.sh
 * and issue 10's 10^6-packet run; only ever inside tools/netns or on
 * memq://). Every packet starts from a good message of the channel's type
 * for the default scenario's system (its LCM type hash, so it passes the
 * first check) and is then, in turn: a random body of random length behind
 * the valid hash; a hostile count (0x10000000, -1, 0, INT32_MAX, ...) as 2
 * or 4 bytes at the next offset of the message; a truncation; trailing
 * bytes; or a message of another type. The estimates name a mission that is
 * never sent, so none is planned and the daemon's state after the flood is
 * the one the missions (valid ones included) leave.
 *
 * usage: reconf-flood [--lcm-url URL] [--packets N] [--seed S] [--rate PPS]
 *          [--health-channel C] [--mission-channel C] [--status-channel C]
 *          [--max-gap-s S] | --version
 * Prints what it sent and the heartbeat it saw; exits 1 when the heartbeat
 * stopped for more than --max-gap-s (default 1.5) or the daemon was not
 * alive at the end, 2 on bad arguments. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, nanosleep */

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/lcm.h>

#include "reconf/messages.h"
#include "reconf/reconf.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint64_t rng = 0x2545f4914f6cdd1du;
static uint32_t next_random(void) {
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return (uint32_t)(rng >> 16);
}

typedef struct {
  int statuses;
  int malformed_statuses;
  double first, last, max_gap;
  int64_t rejected, accepted;
  int alive;
} watch_t;

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  (void)channel;
  watch_t *w = user;
  reconf_status_t s;
  char why[256];
  if (rc_message_status_decode(rbuf->data, rbuf->data_size, &s, why, sizeof why) != RC_OK) {
    w->malformed_statuses++;
    return;
  }
  const double t = now_s();
  if (w->statuses > 0 && t - w->last > w->max_gap) {
    w->max_gap = t - w->last;
  }
  if (w->statuses == 0) {
    w->first = t;
  }
  w->last = t;
  w->statuses++;
  w->rejected = s.rejected;
  w->accepted = s.accepted;
  w->alive = s.alive;
  reconf_status_t_decode_cleanup(&s);
}

static void drain(lcm_t *lcm) {
  for (int i = 0; i < 100000 && lcm_handle_timeout(lcm, 0) > 0; i++) {
  }
}

#define MAX_BYTES 8192
typedef struct {
  unsigned char bytes[MAX_BYTES];
  size_t size;
} packet_t;

static int usage(const char *why) {
  fprintf(stderr, "reconf-flood: %s\nusage: reconf-flood [--lcm-url URL] [--packets N] "
                  "[--seed S] [--rate PPS] [--health-channel C] [--mission-channel C] "
                  "[--status-channel C] [--max-gap-s S]\n",
          why);
  return 2;
}

int main(int argc, char **argv) {
  const char *url = "udpm://239.255.76.67:7667?ttl=0";
  const char *health_channel = "RECONF_HEALTH", *mission_channel = "RECONF_MISSION";
  const char *status_channel = "RECONF_STATUS";
  long long packets = 20000, seed = 1;
  double rate = 0.0, max_gap_s = 1.5;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--version") == 0) {
      printf("reconf-flood %s\n", rc_version_string());
      return fflush(stdout) == 0 ? 0 : 1;
    }
    if (i + 1 >= argc) {
      return usage("every option takes a value");
    }
    const char *k = argv[i], *v = argv[++i];
    char *end = NULL;
    if (strcmp(k, "--lcm-url") == 0) {
      url = v;
    } else if (strcmp(k, "--health-channel") == 0) {
      health_channel = v;
    } else if (strcmp(k, "--mission-channel") == 0) {
      mission_channel = v;
    } else if (strcmp(k, "--status-channel") == 0) {
      status_channel = v;
    } else if (strcmp(k, "--packets") == 0) {
      packets = strtoll(v, &end, 10);
      if (*end || packets < 1 || packets > 100000000) {
        return usage("--packets must be 1..10^8");
      }
    } else if (strcmp(k, "--seed") == 0) {
      seed = strtoll(v, &end, 10);
      if (*end) {
        return usage("--seed must be an integer");
      }
    } else if (strcmp(k, "--rate") == 0) {
      rate = strtod(v, &end);
      if (*end || !(rate >= 0.0)) {
        return usage("--rate must be >= 0 (0: as fast as possible)");
      }
    } else if (strcmp(k, "--max-gap-s") == 0) {
      max_gap_s = strtod(v, &end);
      if (*end || !(max_gap_s > 0.0)) {
        return usage("--max-gap-s must be > 0");
      }
    } else {
      return usage("unknown option");
    }
  }
  rng ^= (uint64_t)seed * 0x9e3779b97f4a7c15u;

  /* the good messages every packet starts from */
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  const rc_system_t *sys = &scenario.system;
  enum { N = 8 };
  double states[RC_MAX_STATE_DIM][N], params[RC_MAX_PARAM_DIM][N], weights[N];
  double *srow[RC_MAX_STATE_DIM], *prow[RC_MAX_PARAM_DIM];
  for (int i = 0; i < N; i++) {
    weights[i] = 1.0 + i;
    for (size_t d = 0; d < sys->state_dim; d++) {
      states[d][i] = 1e-4 * (double)(d + 1);
      srow[d] = states[d];
    }
    for (size_t d = 0; d < sys->param_dim; d++) {
      params[d][i] = 1e-2 * (double)(d + 1);
      prow[d] = params[d];
    }
  }
  static packet_t base[4]; /* health, mission, decision, status */
  reconf_health_estimate_t h = {.timestamp_us = 1, .sequence = 1, .mission_id = "flood-h",
                                .step = 0,
                                .system_fingerprint = (int64_t)rc_system_fingerprint(sys),
                                .particle_count = N, .state_dim = (int32_t)sys->state_dim,
                                .param_dim = (int32_t)sys->param_dim, .states = srow,
                                .params = prow, .weight_count = N, .weights = weights};
  reconf_mission_t m = {.timestamp_us = 1, .mission_id = "flood-m", .total_steps = 16,
                        .first_step = 0, .speed_count = 16, .speed_mps = scenario.speed_mps};
  reconf_decision_t dm;
  rc_decision_storage_t storage;
  rc_message_decision_fill(&dm, &storage, sys, NULL, rc_system_standard(sys), "flood-h", 0, 1,
                           1, 1, "flood");
  reconf_status_t st;
  memset(&st, 0, sizeof st);
  st.mission_id = "flood";
  st.last_error = "flood";
  int n[4] = {reconf_health_estimate_t_encode(base[0].bytes, 0, MAX_BYTES, &h),
              reconf_mission_t_encode(base[1].bytes, 0, MAX_BYTES, &m),
              reconf_decision_t_encode(base[2].bytes, 0, MAX_BYTES, &dm),
              reconf_status_t_encode(base[3].bytes, 0, MAX_BYTES, &st)};
  for (int b = 0; b < 4; b++) {
    if (n[b] < 8) {
      fprintf(stderr, "reconf-flood: cannot encode base message %d\n", b);
      return 1;
    }
    base[b].size = (size_t)n[b];
  }

  lcm_t *lcm = lcm_create(url);
  if (lcm == NULL) {
    fprintf(stderr, "reconf-flood: cannot open LCM at '%s'\n", url);
    return 1;
  }
  watch_t w = {0};
  lcm_subscribe(lcm, status_channel, on_status, &w);

  static const uint32_t hostile[] = {0x10000000u, 0xffffffffu, 0u,          1u,
                                     0x7fffffffu, 0x80000000u, 0x00010000u, 0x0000ffffu,
                                     0x20000001u, 0x40000000u};
  const size_t hostile_count = sizeof hostile / sizeof hostile[0];
  long long sent[2] = {0, 0}, kinds[5] = {0};
  size_t offset[2] = {8, 8};
  unsigned hostile_at[2] = {0, 0};
  static packet_t p;
  const double start = now_s();
  for (long long i = 0; i < packets; i++) {
    const int c = (int)(i % 2); /* 0 health, 1 mission */
    const packet_t *b = &base[c];
    const int kind = (int)((i / 2) % 5);
    kinds[kind]++;
    if (kind == 0) { /* random body behind the valid hash */
      p.size = 8 + next_random() % (2 * b->size);
      memcpy(p.bytes, b->bytes, 8);
      for (size_t k = 8; k < p.size; k++) {
        p.bytes[k] = (unsigned char)(next_random() % 3 == 0 ? next_random() : next_random() % 4);
      }
    } else if (kind == 1) { /* a hostile count at the next offset, 2 or 4 bytes */
      p = *b;
      const uint32_t v = hostile[hostile_at[c] % hostile_count];
      const int width = (hostile_at[c] / hostile_count) % 2 ? 2 : 4;
      for (int k = 0; k < width && offset[c] + (size_t)k < p.size; k++) {
        p.bytes[offset[c] + (size_t)k] = (unsigned char)(v >> (8 * (width - 1 - k)));
      }
      if (++hostile_at[c] % (2 * hostile_count) == 0) {
        offset[c] = offset[c] + 1 < b->size ? offset[c] + 1 : 8;
      }
    } else if (kind == 2) { /* truncation */
      p = *b;
      p.size = next_random() % b->size;
    } else if (kind == 3) { /* trailing bytes */
      p = *b;
      const size_t extra = 1 + next_random() % 16;
      for (size_t k = 0; k < extra; k++) {
        p.bytes[p.size + k] = (unsigned char)next_random();
      }
      p.size += extra;
    } else { /* another type (decision, status or the other input) */
      const int other = (int)(next_random() % 3);
      p = base[other == 0 ? 1 - c : 2 + (other - 1)];
    }
    lcm_publish(lcm, c == 0 ? health_channel : mission_channel, p.bytes, (unsigned)p.size);
    sent[c]++;
    if (i % 32 == 0) {
      drain(lcm);
    }
    if (rate > 0.0) {
      const double due = start + (double)(i + 1) / rate;
      double left = due - now_s();
      if (left > 0) {
        struct timespec ts = {.tv_sec = (time_t)left,
                              .tv_nsec = (long)((left - (double)(time_t)left) * 1e9)};
        nanosleep(&ts, NULL);
      }
    }
  }
  const double flood_s = now_s() - start;
  /* the heartbeat must keep coming afterwards too */
  const double until = now_s() + 2.5;
  while (now_s() < until) {
    lcm_handle_timeout(lcm, 100);
  }
  const double since_last = w.statuses > 0 ? now_s() - w.last : -1.0;
  if (since_last > w.max_gap) {
    w.max_gap = since_last;
  }
  printf("flood: %lld packets (%lld health, %lld mission: %lld random bodies, %lld hostile "
         "counts, %lld truncations, %lld trailing, %lld other types) in %.1f s (%.0f/s)\n",
         packets, sent[0], sent[1], kinds[0], kinds[1], kinds[2], kinds[3], kinds[4], flood_s,
         (double)packets / flood_s);
  printf("heartbeat: %d statuses (%d malformed), longest gap %.3f s, alive %d, daemon counts "
         "%lld accepted, %lld rejected\n",
         w.statuses, w.malformed_statuses, w.max_gap, w.alive, (long long)w.accepted,
         (long long)w.rejected);
  lcm_destroy(lcm);
  if (w.statuses == 0 || !w.alive || w.max_gap > max_gap_s) {
    fprintf(stderr, "reconf-flood: the daemon's heartbeat %s\n",
            w.statuses == 0 ? "never came" : "stopped");
    return 1;
  }
  return 0;
}
