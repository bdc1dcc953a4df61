/* Writes the seed corpus of fuzz_messages and fuzz_daemon (committed under
 * tests/fuzz/corpus/): good messages of every type for the default
 * scenario's system and mission "m1", and the packets that crash lcm-gen
 * 1.3.1's decoders (a health estimate with weight_count or particle_count
 * 0x10000000, a mission with speed_count 0x10000000, mission id lengths of
 * -1 and 0, unterminated strings, trailing bytes, a decision with
 * unit_count -1), a mission with uncertain demand (and a bad count of its
 * standard deviations), one with two sea states (and counts 9 and -1), a
 * planned decision with the root's alternatives
 * (and with their count over the bound), and an advice (good, and with
 * speed_count 0x10000000 and -1). fuzz_daemon's seeds carry the channel byte first (0
 * health, 1 mission). For fuzz_scenario, one scenario per built-in kind,
 * written from the kind's own table: a group of two units of the kind on
 * a chain of the one stage it delivers, every key at its default (the
 * dump), a demand mission. usage: fuzz_seeds CORPUS_DIR (it must hold
 * messages/, daemon/ and scenario/) */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/messages.h"
#include "reconf/reconf.h"
#include "reconf/wire.h"

static const char *dir;

static void put(const char *harness, const char *name, int channel, const unsigned char *buf,
                size_t size) {
  char path[1024];
  snprintf(path, sizeof path, "%s/%s/%s", dir, harness, name);
  FILE *f = fopen(path, "wb");
  if (f == NULL) {
    perror(path);
    exit(1);
  }
  if (channel >= 0) {
    fputc(channel, f);
  }
  fwrite(buf, 1, size, f);
  fclose(f);
}

/* Both harnesses; channel -1: fuzz_messages only. */
static void seed(const char *name, int channel, const unsigned char *buf, size_t size) {
  put("messages", name, -1, buf, size);
  if (channel >= 0) {
    put("daemon", name, channel, buf, size);
  }
}

/* scenario/kind_NAME.ini for every built-in kind (see the header). */
static void kind_seeds(void) {
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  static char text[1 << 15], dumped[1 << 17];
  for (size_t i = 0; i < kinds.count; i++) {
    const rc_kind_t *k = kinds.kind[i];
    snprintf(text, sizeof text,
             "[chain]\nstages = %s\nunits = %s\n[mission]\ndemands = 1, 2, 3\n"
             "[system]\ngroups = g\n[g]\nkind = %s\nunits = U1, U2\n",
             k->delivers, k->capacity_unit, k->name);
    rc_scenario_t s;
    rc_scenario_default(&s);
    rc_scenario_error_t err;
    if (rc_scenario_parse(&s, text, &err) != RC_OK) {
      fprintf(stderr, "fuzz_seeds: kind %s: %s\n", k->name, err.message);
      exit(1);
    }
    const size_t n = rc_scenario_dump(&s, dumped, sizeof dumped);
    if (n == 0 || n >= sizeof dumped) {
      fprintf(stderr, "fuzz_seeds: kind %s: the dump does not fit\n", k->name);
      exit(1);
    }
    char name[64];
    snprintf(name, sizeof name, "kind_%s.ini", k->name);
    put("scenario", name, -1, (const unsigned char *)dumped, n);
  }
}

/* The offset of a top-level field in a packet that passed rc_wire_check. */
static size_t offset_of(const rc_wire_type_t *t, const unsigned char *buf, const char *name) {
  int64_t val[RC_WIRE_MAX_FIELDS] = {0};
  static const size_t bytes[] = {1, 2, 4, 8, 8, 1, 0};
  size_t at = 8;
  for (size_t i = 0; i < t->fields; i++) {
    const rc_wire_field_t *f = &t->field[i];
    if (strcmp(f->name, name) == 0) {
      return at;
    }
    size_t count = 1;
    for (int d = 0; d < 2 && f->dim[d] != NULL; d++) {
      count *= (size_t)val[rc_wire_field_index(t, f->dim[d])];
    }
    for (size_t e = 0; e < count; e++) {
      if (f->kind == RC_WIRE_STRING) {
        const uint32_t len = (uint32_t)buf[at] << 24 | (uint32_t)buf[at + 1] << 16 |
                             (uint32_t)buf[at + 2] << 8 | buf[at + 3];
        at += 4 + len;
        continue;
      }
      int64_t x = 0;
      for (size_t b = 0; b < bytes[f->kind]; b++) {
        x = x << 8 | buf[at + b];
      }
      if (f->kind == RC_WIRE_INT16) {
        x = (int16_t)x;
      } else if (f->kind == RC_WIRE_INT32) {
        x = (int32_t)x;
      }
      val[i] = x;
      at += bytes[f->kind];
    }
  }
  fprintf(stderr, "no field %s\n", name);
  exit(1);
}

static void put32(unsigned char *p, uint32_t v) {
  for (int b = 0; b < 4; b++) {
    p[b] = (unsigned char)(v >> (24 - 8 * b));
  }
}

/* A copy of buf with the 4 bytes at field `name` (+ skip) set to v. */
static void patched(const char *name, int channel, const rc_wire_type_t *t,
                    const unsigned char *buf, size_t size, const char *field, size_t skip,
                    uint32_t v) {
  unsigned char *bad = malloc(size);
  memcpy(bad, buf, size);
  put32(bad + offset_of(t, buf, field) + skip, v);
  seed(name, channel, bad, size);
  free(bad);
}

static unsigned char big[1 << 16];

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: fuzz_seeds CORPUS_DIR\n");
    return 2;
  }
  dir = argv[1];
  kind_seeds();
  rc_scenario_t scenario;
  rc_scenario_default(&scenario);
  const rc_system_t *sys = &scenario.system;

  /* health estimates: 4 prior-like particles of the default system */
  enum { N = 4 };
  double states[RC_MAX_STATE_DIM][N], params[RC_MAX_PARAM_DIM][N], weights[N] = {1, 2, 3, 4};
  double *srow[RC_MAX_STATE_DIM], *prow[RC_MAX_PARAM_DIM];
  for (size_t d = 0; d < sys->state_dim; d++) {
    for (int i = 0; i < N; i++) {
      states[d][i] = 1e-4 * (double)(d + 1) + 1e-6 * i;
    }
    srow[d] = states[d];
  }
  for (size_t d = 0; d < sys->param_dim; d++) {
    for (int i = 0; i < N; i++) {
      params[d][i] = 1e-2 * (double)(d + 1) + 1e-5 * i;
    }
    prow[d] = params[d];
  }
  reconf_health_estimate_t h = {.timestamp_us = 1, .sequence = 10, .mission_id = "m1",
                                .step = 3,
                                .system_fingerprint = (int64_t)rc_system_fingerprint(sys),
                                .particle_count = N, .state_dim = (int32_t)sys->state_dim,
                                .param_dim = (int32_t)sys->param_dim, .states = srow,
                                .params = prow, .weight_count = N, .weights = weights};
  int n = reconf_health_estimate_t_encode(big, 0, sizeof big, &h);
  const rc_wire_type_t *ht = &rc_wire_health_estimate;
  seed("health_ok", 0, big, (size_t)n);
  patched("health_weight_count_0x10000000", 0, ht, big, (size_t)n, "weight_count", 0,
          0x10000000u);
  patched("health_particle_count_0x10000000", 0, ht, big, (size_t)n, "particle_count", 0,
          0x10000000u);
  patched("health_id_length_minus1", 0, ht, big, (size_t)n, "mission_id", 0, 0xffffffffu);
  patched("health_id_length_0", 0, ht, big, (size_t)n, "mission_id", 0, 0u);
  patched("health_id_unterminated", 0, ht, big, (size_t)n, "mission_id", 4, 0x6d317878u);
  big[n] = 0;
  seed("health_trailing_byte", 0, big, (size_t)n + 1);
  seed("health_truncated", 0, big, (size_t)n - 5);
  h.weight_count = 0;
  h.sequence = 11;
  h.step = 4;
  n = reconf_health_estimate_t_encode(big, 0, sizeof big, &h);
  seed("health_equal_weights", 0, big, (size_t)n);

  /* missions */
  reconf_mission_t m = {.timestamp_us = 1, .mission_id = "m1", .total_steps = 16,
                        .first_step = 0, .speed_count = 16, .speed_mps = scenario.speed_mps};
  const rc_wire_type_t *mt = &rc_wire_mission;
  n = reconf_mission_t_encode(big, 0, sizeof big, &m);
  seed("mission_ok", 1, big, (size_t)n);
  patched("mission_speed_count_0x10000000", 1, mt, big, (size_t)n, "speed_count", 0,
          0x10000000u);
  patched("mission_id_length_minus1", 1, mt, big, (size_t)n, "mission_id", 0, 0xffffffffu);
  patched("mission_id_length_0", 1, mt, big, (size_t)n, "mission_id", 0, 0u);
  patched("mission_id_unterminated", 1, mt, big, (size_t)n, "mission_id", 4, 0x6d317878u);
  big[n] = 0;
  seed("mission_trailing_byte", 1, big, (size_t)n + 1);
  m.first_step = 12;
  m.speed_count = 4;
  n = reconf_mission_t_encode(big, 0, sizeof big, &m);
  seed("mission_update", 1, big, (size_t)n);
  /* uncertain demand: a standard deviation per speed, and a count that is
   * neither 0 nor speed_count */
  double sd[16];
  for (int t = 0; t < 16; t++) {
    sd[t] = 0.05 * scenario.speed_mps[t];
  }
  m.first_step = 0;
  m.speed_count = 16;
  m.speed_sd_count = 16;
  m.speed_sd_mps = sd;
  n = reconf_mission_t_encode(big, 0, sizeof big, &m);
  seed("mission_uncertain", 1, big, (size_t)n);
  patched("mission_speed_sd_count_3", 1, mt, big, (size_t)n, "speed_sd_count", 0, 3u);
  /* sea states: two weighted states, and a count past RC_MAX_SEA_STATES */
  double sea_weights[] = {0.8, 0.2}, sea_factors[] = {1.0, 1.1};
  m.sea_state_count = 2;
  m.sea_state_weight = sea_weights;
  m.sea_state_speed_factor = sea_factors;
  n = reconf_mission_t_encode(big, 0, sizeof big, &m);
  seed("mission_sea_states", 1, big, (size_t)n);
  patched("mission_sea_state_count_9", 1, mt, big, (size_t)n, "sea_state_count", 0, 9u);
  patched("mission_sea_state_count_minus1", 1, mt, big, (size_t)n, "sea_state_count", 0,
          0xffffffffu);

  /* a decision (a fallback) and a status, also sent on the health channel */
  reconf_decision_t dm;
  rc_decision_storage_t storage;
  rc_message_decision_fill(&dm, &storage, sys, NULL, rc_system_standard(sys), "m1", 3, 10, 1, 1,
                           "fallback");
  n = reconf_decision_t_encode(big, 0, sizeof big, &dm);
  seed("decision_ok", 0, big, (size_t)n);
  patched("decision_unit_count_minus1", -1, &rc_wire_decision, big, (size_t)n, "unit_count", 0,
          0xffff0000u);
  patched("decision_plan_steps_0x10000000", -1, &rc_wire_decision, big, (size_t)n,
          "plan_steps", 0, 0x10000000u);
  /* a planned decision with the root's alternatives, and their count too big */
  static rc_plan_t plan;
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t alternatives = rc_system_allowed_list(sys, 3, allowed);
  plan.steps = 13;
  plan.chosen = allowed[0];
  plan.stats.iterations = (uint64_t)alternatives;
  for (size_t k = 0; k < plan.steps; k++) {
    plan.plan[k] = allowed[0];
  }
  static rc_alternative_t alt[RC_MAX_CONFIGURATIONS];
  for (size_t k = 0; k < alternatives; k++) {
    alt[k] = (rc_alternative_t){.configuration = allowed[k], .visits = 1, .value = -0.5,
                                .continuation_risk = 0.5, .continuation_success = 0.5,
                                .continuation_exact = k == 0,
                                .chosen = k == 0};
  }
  rc_message_decision_fill(&dm, &storage, sys, &plan, -1, "m1", 3, 11, 1, 0, "planned");
  rc_message_decision_explain(&dm, &storage, alt, alternatives);
  n = reconf_decision_t_encode(big, 0, sizeof big, &dm);
  seed("decision_explained", -1, big, (size_t)n);
  patched("decision_alternative_count_0x7fff", -1, &rc_wire_decision, big, (size_t)n,
          "alternative_count", 0, 0x7fff0000u);
  reconf_status_t st;
  memset(&st, 0, sizeof st);
  /* every string of the status "" (lcm-gen needs them non-NULL) */
  st.last_error = "";
  st.mission_id = "m1";
  st.alive = 1;
  n = reconf_status_t_encode(big, 0, sizeof big, &st);
  if (n < 0) {
    fprintf(stderr, "status: cannot encode (a new string field?)\n");
    return 1;
  }
  seed("status_ok", 1, big, (size_t)n);
  patched("status_last_error_length_minus1", -1, &rc_wire_status, big, (size_t)n, "last_error",
          0, 0xffffffffu);
  /* an advice on the last three steps (docs/advice.md) */
  rc_advice_t a = {.sought = 1, .reached = 1, .step = 13, .steps = 16, .success_before = 0.5,
                   .success = 0.95, .lowered_m = 1260.0, .given_up_m = 1260.0,
                   .changed_steps = 1, .seconds = 0.25};
  memcpy(a.speed_mps, scenario.speed_mps, sizeof a.speed_mps);
  a.speed_mps[15] -= 0.1;
  a.plan.steps = 3;
  reconf_advice_t am;
  rc_advice_storage_t astorage;
  rc_message_advice_fill(&am, &astorage, sys, &a, "m1", 10, 1);
  n = reconf_advice_t_encode(big, 0, sizeof big, &am);
  seed("advice_ok", -1, big, (size_t)n);
  patched("advice_speed_count_0x10000000", -1, &rc_wire_advice, big, (size_t)n, "speed_count", 0,
          0x10000000u);
  patched("advice_speed_count_minus1", -1, &rc_wire_advice, big, (size_t)n, "speed_count", 0,
          0xffffffffu);
  return 0;
}
