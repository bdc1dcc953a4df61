/* The LCM message types (lcmtypes/): every type survives an encode/decode
 * round trip field for field (an estimate of any dims, a decision with its
 * configuration's name and units), truncated or foreign bytes are refused,
 * and a message published on LCM's in-process memq:// provider arrives
 * intact. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <lcm/lcm.h>

#include "reconf/messages.h"
#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

#define N 3
/* Any dims: here those of a three-genset, two-motor system. */
#define STATE_DIM 5
#define PARAM_DIM 8

typedef struct {
  double states[STATE_DIM][N];
  double params[PARAM_DIM][N];
  double *state_rows[STATE_DIM];
  double *param_rows[PARAM_DIM];
  double weights[N];
  char mission_id[16];
  reconf_health_estimate_t msg;
} estimate_fixture_t;

/* Distinct values everywhere, so a swapped or dropped field shows. */
static void make_estimate(estimate_fixture_t *f, int with_weights) {
  for (int d = 0; d < STATE_DIM; d++) {
    for (int i = 0; i < N; i++) {
      f->states[d][i] = 1e-3 * (d + 1) + 1e-6 * (i + 1);
    }
    f->state_rows[d] = f->states[d];
  }
  for (int d = 0; d < PARAM_DIM; d++) {
    for (int i = 0; i < N; i++) {
      f->params[d][i] = 1e-1 * (d + 1) + 1e-6 * (i + 1);
    }
    f->param_rows[d] = f->params[d];
  }
  for (int i = 0; i < N; i++) {
    f->weights[i] = 0.25 * (i + 1);
  }
  strcpy(f->mission_id, "mission-7");
  reconf_health_estimate_t *m = &f->msg;
  memset(m, 0, sizeof *m);
  m->timestamp_us = 1700000000123456LL;
  m->sequence = 42;
  m->mission_id = f->mission_id;
  m->step = 5;
  m->system_fingerprint = (int64_t)0x8badf00ddeadbeefULL;
  m->particle_count = N;
  m->state_dim = STATE_DIM;
  m->param_dim = PARAM_DIM;
  m->states = f->state_rows;
  m->params = f->param_rows;
  m->weight_count = with_weights ? N : 0;
  m->weights = with_weights ? f->weights : NULL;
}

static void assert_same_array(const double *a, const double *b, int n) {
  for (int i = 0; i < n; i++) {
    assert_true(a[i] == b[i]);
  }
}

static void assert_same_estimate(const reconf_health_estimate_t *a,
                                 const reconf_health_estimate_t *b) {
  assert_true(a->timestamp_us == b->timestamp_us);
  assert_true(a->sequence == b->sequence);
  assert_string_equal(a->mission_id, b->mission_id);
  assert_int_equal(a->step, b->step);
  assert_true(a->system_fingerprint == b->system_fingerprint);
  assert_int_equal(a->particle_count, b->particle_count);
  assert_int_equal(a->state_dim, b->state_dim);
  assert_int_equal(a->param_dim, b->param_dim);
  const int n = a->particle_count;
  for (int d = 0; d < a->state_dim; d++) {
    assert_same_array(a->states[d], b->states[d], n);
  }
  for (int d = 0; d < a->param_dim; d++) {
    assert_same_array(a->params[d], b->params[d], n);
  }
  assert_int_equal(a->weight_count, b->weight_count);
  assert_same_array(a->weights, b->weights, a->weight_count);
}

static void health_estimate_round_trips_with_and_without_weights(void **state) {
  (void)state;
  for (int with_weights = 0; with_weights < 2; with_weights++) {
    estimate_fixture_t f;
    make_estimate(&f, with_weights);
    const int size = reconf_health_estimate_t_encoded_size(&f.msg);
    assert_true(size > (int)((STATE_DIM + PARAM_DIM) * N * sizeof(double)));
    unsigned char *buf = malloc((size_t)size);
    assert_non_null(buf);
    assert_int_equal(reconf_health_estimate_t_encode(buf, 0, size, &f.msg), size);
    reconf_health_estimate_t back;
    assert_int_equal(reconf_health_estimate_t_decode(buf, 0, size, &back), size);
    assert_same_estimate(&f.msg, &back);
    reconf_health_estimate_t_decode_cleanup(&back);
    /* the adapter's checked decode gives the same */
    char why[200];
    assert_int_equal(rc_message_health_decode(buf, (size_t)size, N, &back, why, sizeof why),
                     RC_OK);
    assert_same_estimate(&f.msg, &back);
    reconf_health_estimate_t_decode_cleanup(&back);
    free(buf);
  }
}

/* lcm-gen's decoder cannot be cleaned up after failing inside a 2-D array
 * (it leaves row pointers unset), so truncated bytes go through the
 * adapter's structural check, which refuses every cut before decoding (the
 * sanitizer build checks that nothing leaks). */
static void truncated_estimate_is_refused(void **state) {
  (void)state;
  estimate_fixture_t f;
  make_estimate(&f, 1);
  const int size = reconf_health_estimate_t_encoded_size(&f.msg);
  unsigned char *buf = malloc((size_t)size);
  assert_non_null(buf);
  assert_int_equal(reconf_health_estimate_t_encode(buf, 0, size, &f.msg), size);
  /* too small a buffer to encode into */
  assert_true(reconf_health_estimate_t_encode(buf, 0, size - 1, &f.msg) < 0);
  for (int cut = 0; cut < size; cut++) {
    reconf_health_estimate_t back;
    char why[200];
    assert_int_equal(rc_message_health_decode(buf, (size_t)cut, N, &back, why, sizeof why),
                     RC_E_INVALID_ARG);
  }
  free(buf);
}

static void a_mission_is_not_read_as_an_estimate(void **state) {
  (void)state;
  double speeds[4] = {4.4, 5.35, 4.2, 6.1};
  reconf_mission_t mission = {.timestamp_us = 1, .mission_id = "m", .total_steps = 4,
                              .first_step = 0, .speed_count = 4, .speed_mps = speeds};
  const int size = reconf_mission_t_encoded_size(&mission);
  unsigned char buf[256];
  assert_true(size <= (int)sizeof buf);
  assert_int_equal(reconf_mission_t_encode(buf, 0, size, &mission), size);
  reconf_health_estimate_t wrong;
  assert_true(reconf_health_estimate_t_decode(buf, 0, size, &wrong) < 0); /* by the hash */
  char why[200];
  assert_int_equal(rc_message_health_decode(buf, (size_t)size, 10, &wrong, why, sizeof why),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(why, "not a reconf.health_estimate_t"));
  reconf_mission_t back;
  assert_int_equal(reconf_mission_t_decode(buf, 0, size, &back), size);
  assert_string_equal(back.mission_id, "m");
  assert_int_equal(back.total_steps, 4);
  assert_int_equal(back.first_step, 0);
  assert_int_equal(back.speed_count, 4);
  assert_same_array(back.speed_mps, speeds, 4);
  reconf_mission_t_decode_cleanup(&back);
}

static void make_decision(reconf_decision_t *d, int16_t *plan, double *risk, int8_t *on) {
  for (int k = 0; k < 3; k++) {
    plan[k] = (int16_t)(20 - 3 * k);
    risk[k] = 0.01 * (k + 1);
  }
  const int8_t units[5] = {1, 0, 1, 1, 0};
  memcpy(on, units, sizeof units);
  *d = (reconf_decision_t){
      .timestamp_us = 99, .mission_id = "mission-7", .step = 13, .health_sequence = 42,
      .system_fingerprint = (int64_t)0x8badf00ddeadbeefULL, .configuration = 20,
      .configuration_name = "E1+E3/M1", .unit_count = 5, .unit_on = on,
      .predicted_risk = 0.01, .plan_steps = 3, .plan_configuration = plan, .plan_risk = risk,
      .iterations = 10000, .nodes = 10001, .arena_bytes = 34000000, .decision_s = 0.7,
      .status_code = 0, .status_text = "planned"};
}

static void decision_and_status_round_trip(void **state) {
  (void)state;
  int16_t plan[3];
  double risk[3];
  int8_t on[5];
  reconf_decision_t d;
  make_decision(&d, plan, risk, on);
  unsigned char buf[512];
  int size = reconf_decision_t_encoded_size(&d);
  assert_int_equal(reconf_decision_t_encode(buf, 0, (int)sizeof buf, &d), size);
  reconf_decision_t back;
  assert_int_equal(reconf_decision_t_decode(buf, 0, size, &back), size);
  assert_string_equal(back.mission_id, d.mission_id);
  assert_int_equal(back.step, 13);
  assert_true(back.health_sequence == 42);
  assert_true(back.system_fingerprint == d.system_fingerprint);
  assert_int_equal(back.configuration, 20);
  assert_string_equal(back.configuration_name, "E1+E3/M1");
  assert_int_equal(back.unit_count, 5);
  for (int u = 0; u < 5; u++) {
    assert_int_equal(back.unit_on[u], on[u]);
  }
  assert_true(back.predicted_risk == 0.01);
  assert_int_equal(back.plan_steps, 3);
  for (int k = 0; k < 3; k++) {
    assert_int_equal(back.plan_configuration[k], plan[k]);
    assert_true(back.plan_risk[k] == risk[k]);
  }
  assert_true(back.iterations == 10000 && back.nodes == 10001 && back.arena_bytes == 34000000);
  assert_true(back.decision_s == 0.7);
  assert_string_equal(back.status_text, "planned");
  reconf_decision_t_decode_cleanup(&back);

  reconf_status_t st = {.timestamp_us = 5, .alive = 1, .mission_id = "", .accepted = 7,
                        .rejected = 2,
                        .last_error = "states[0][3] (E1 leak_area_m2): NaN or infinity"};
  size = reconf_status_t_encoded_size(&st);
  assert_int_equal(reconf_status_t_encode(buf, 0, (int)sizeof buf, &st), size);
  reconf_status_t st_back;
  assert_int_equal(reconf_status_t_decode(buf, 0, size, &st_back), size);
  assert_int_equal(st_back.alive, 1);
  assert_true(st_back.accepted == 7 && st_back.rejected == 2);
  assert_string_equal(st_back.last_error, st.last_error);
  reconf_status_t_decode_cleanup(&st_back);
}

typedef struct {
  int received;
  reconf_decision_t copy; /* scalars only are read after the handler */
  int unit_count;
  char name[64];
} inbox_t;

static void on_decision(const lcm_recv_buf_t *rbuf, const char *channel,
                        const reconf_decision_t *msg, void *user) {
  (void)rbuf;
  assert_string_equal(channel, "RECONF_DECISION");
  inbox_t *in = user;
  in->received++;
  in->copy = *msg;
  in->unit_count = msg->unit_count;
  snprintf(in->name, sizeof in->name, "%s", msg->configuration_name);
}

static void decision_arrives_over_memq(void **state) {
  (void)state;
  lcm_t *lcm = lcm_create("memq://");
  assert_non_null(lcm);
  inbox_t in = {0};
  reconf_decision_t_subscription_t *sub =
      reconf_decision_t_subscribe(lcm, "RECONF_DECISION", on_decision, &in);
  assert_non_null(sub);
  int16_t plan[3];
  double risk[3];
  int8_t on[5];
  reconf_decision_t d;
  make_decision(&d, plan, risk, on);
  assert_int_equal(reconf_decision_t_publish(lcm, "RECONF_DECISION", &d), 0);
  assert_true(lcm_handle_timeout(lcm, 1000) > 0);
  assert_int_equal(in.received, 1);
  assert_int_equal(in.copy.step, 13);
  assert_true(in.copy.health_sequence == 42);
  assert_int_equal(in.copy.plan_steps, 3);
  assert_int_equal(in.copy.configuration, 20);
  assert_int_equal(in.unit_count, 5);
  assert_string_equal(in.name, "E1+E3/M1");
  reconf_decision_t_unsubscribe(lcm, sub);
  lcm_destroy(lcm);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(health_estimate_round_trips_with_and_without_weights),
      cmocka_unit_test(truncated_estimate_is_refused),
      cmocka_unit_test(a_mission_is_not_read_as_an_estimate),
      cmocka_unit_test(decision_and_status_round_trip),
      cmocka_unit_test(decision_arrives_over_memq),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
