/* The LCM message types (lcmtypes/): every type survives an encode/decode
 * round trip field for field, truncated or foreign bytes are refused, and a
 * message published on LCM's in-process memq:// provider arrives intact. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <lcm/lcm.h>

#include "reconf_decision_t.h"
#include "reconf_health_estimate_t.h"
#include "reconf_mission_t.h"
#include "reconf_status_t.h"

#define N 3

typedef struct {
  double arrays[11][N];
  char mission_id[16];
  reconf_health_estimate_t msg;
} estimate_fixture_t;

/* Distinct values everywhere, so a swapped or dropped field shows. */
static void make_estimate(estimate_fixture_t *f, int with_weights) {
  for (int a = 0; a < 11; a++) {
    for (int i = 0; i < N; i++) {
      f->arrays[a][i] = 1e-3 * (a + 1) + 1e-6 * (i + 1);
    }
  }
  strcpy(f->mission_id, "mission-7");
  reconf_health_estimate_t *m = &f->msg;
  memset(m, 0, sizeof *m);
  m->timestamp_us = 1700000000123456LL;
  m->sequence = 42;
  m->mission_id = f->mission_id;
  m->step = 5;
  m->particle_count = N;
  double **fields[10] = {&m->leak_area_1_m2, &m->leak_area_2_m2, &m->eccentricity_1,
                         &m->eccentricity_2, &m->c_p_1,          &m->c_n_1,
                         &m->c_p_2,          &m->c_n_2,          &m->alpha_1,
                         &m->alpha_2};
  for (int a = 0; a < 10; a++) {
    *fields[a] = f->arrays[a];
  }
  m->weight_count = with_weights ? N : 0;
  m->weights = with_weights ? f->arrays[10] : NULL;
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
  assert_int_equal(a->particle_count, b->particle_count);
  const int n = a->particle_count;
  assert_same_array(a->leak_area_1_m2, b->leak_area_1_m2, n);
  assert_same_array(a->leak_area_2_m2, b->leak_area_2_m2, n);
  assert_same_array(a->eccentricity_1, b->eccentricity_1, n);
  assert_same_array(a->eccentricity_2, b->eccentricity_2, n);
  assert_same_array(a->c_p_1, b->c_p_1, n);
  assert_same_array(a->c_n_1, b->c_n_1, n);
  assert_same_array(a->c_p_2, b->c_p_2, n);
  assert_same_array(a->c_n_2, b->c_n_2, n);
  assert_same_array(a->alpha_1, b->alpha_1, n);
  assert_same_array(a->alpha_2, b->alpha_2, n);
  assert_int_equal(a->weight_count, b->weight_count);
  assert_same_array(a->weights, b->weights, a->weight_count);
}

static void health_estimate_round_trips_with_and_without_weights(void **state) {
  (void)state;
  for (int with_weights = 0; with_weights < 2; with_weights++) {
    estimate_fixture_t f;
    make_estimate(&f, with_weights);
    const int size = reconf_health_estimate_t_encoded_size(&f.msg);
    assert_true(size > (int)(10 * N * sizeof(double)));
    unsigned char *buf = malloc((size_t)size);
    assert_non_null(buf);
    assert_int_equal(reconf_health_estimate_t_encode(buf, 0, size, &f.msg), size);
    reconf_health_estimate_t back;
    assert_int_equal(reconf_health_estimate_t_decode(buf, 0, size, &back), size);
    assert_same_estimate(&f.msg, &back);
    reconf_health_estimate_t_decode_cleanup(&back);
    free(buf);
  }
}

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
  /* lcm-gen's decode leaves what it allocated before failing; zeroing the
   * struct first and cleaning up after frees it (the sanitizer build checks
   * that nothing leaks). The daemon must do the same with hostile input. */
  for (int cut = 0; cut < size; cut += 7) {
    reconf_health_estimate_t back;
    memset(&back, 0, sizeof back);
    assert_true(reconf_health_estimate_t_decode(buf, 0, cut, &back) < 0);
    reconf_health_estimate_t_decode_cleanup(&back);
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
  assert_true(reconf_health_estimate_t_decode(buf, 0, size, &wrong) < 0);
  reconf_mission_t back;
  assert_int_equal(reconf_mission_t_decode(buf, 0, size, &back), size);
  assert_string_equal(back.mission_id, "m");
  assert_int_equal(back.total_steps, 4);
  assert_int_equal(back.first_step, 0);
  assert_int_equal(back.speed_count, 4);
  assert_same_array(back.speed_mps, speeds, 4);
  reconf_mission_t_decode_cleanup(&back);
}

static void make_decision(reconf_decision_t *d, int8_t *eng, int8_t *mot, double *risk) {
  for (int k = 0; k < 3; k++) {
    eng[k] = (int8_t)(k + 1);
    mot[k] = (int8_t)(3 - k);
    risk[k] = 0.01 * (k + 1);
  }
  *d = (reconf_decision_t){
      .timestamp_us = 99, .mission_id = "mission-7", .step = 13, .health_sequence = 42,
      .engines = 3, .motors = 2, .predicted_risk = 0.01, .plan_steps = 3,
      .plan_engines = eng, .plan_motors = mot, .plan_risk = risk, .iterations = 10000,
      .nodes = 10001, .arena_bytes = 34000000, .decision_s = 0.7, .status_code = 0,
      .status_text = "planned"};
}

static void decision_and_status_round_trip(void **state) {
  (void)state;
  int8_t eng[3], mot[3];
  double risk[3];
  reconf_decision_t d;
  make_decision(&d, eng, mot, risk);
  unsigned char buf[512];
  int size = reconf_decision_t_encoded_size(&d);
  assert_int_equal(reconf_decision_t_encode(buf, 0, (int)sizeof buf, &d), size);
  reconf_decision_t back;
  assert_int_equal(reconf_decision_t_decode(buf, 0, size, &back), size);
  assert_string_equal(back.mission_id, d.mission_id);
  assert_int_equal(back.step, 13);
  assert_true(back.health_sequence == 42);
  assert_int_equal(back.engines, 3);
  assert_int_equal(back.motors, 2);
  assert_int_equal(back.plan_steps, 3);
  for (int k = 0; k < 3; k++) {
    assert_int_equal(back.plan_engines[k], eng[k]);
    assert_int_equal(back.plan_motors[k], mot[k]);
    assert_true(back.plan_risk[k] == risk[k]);
  }
  assert_true(back.iterations == 10000 && back.nodes == 10001 && back.arena_bytes == 34000000);
  assert_true(back.decision_s == 0.7);
  assert_string_equal(back.status_text, "planned");
  reconf_decision_t_decode_cleanup(&back);

  reconf_status_t st = {.timestamp_us = 5, .alive = 1, .accepted = 7, .rejected = 2,
                        .last_error = "NaN in leak_area_1_m2"};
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
  reconf_decision_t copy;
} inbox_t;

static void on_decision(const lcm_recv_buf_t *rbuf, const char *channel,
                        const reconf_decision_t *msg, void *user) {
  (void)rbuf;
  assert_string_equal(channel, "RECONF_DECISION");
  inbox_t *in = user;
  in->received++;
  in->copy = *msg; /* scalars only are read after the handler */
}

static void decision_arrives_over_memq(void **state) {
  (void)state;
  lcm_t *lcm = lcm_create("memq://");
  assert_non_null(lcm);
  inbox_t in = {0};
  reconf_decision_t_subscription_t *sub =
      reconf_decision_t_subscribe(lcm, "RECONF_DECISION", on_decision, &in);
  assert_non_null(sub);
  int8_t eng[3], mot[3];
  double risk[3];
  reconf_decision_t d;
  make_decision(&d, eng, mot, risk);
  assert_int_equal(reconf_decision_t_publish(lcm, "RECONF_DECISION", &d), 0);
  assert_true(lcm_handle_timeout(lcm, 1000) > 0);
  assert_int_equal(in.received, 1);
  assert_int_equal(in.copy.step, 13);
  assert_true(in.copy.health_sequence == 42);
  assert_int_equal(in.copy.plan_steps, 3);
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
