/* Unit kinds (reconf/kind.h): the built-in tables are sound and are the
 * physics they wrap (the boost leak's step is rc_engine_integrate, the
 * eccentricity's Eq. 17), the registry refuses unsound tables and repeated
 * names, and a scenario can use a kind a program registers, through the
 * parser, the dump, the chain and the planner. */
#include "unit.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/reconf.h"
#include "system_fixture.h"

static void the_built_in_tables_are_sound(void **state) {
  (void)state;
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  assert_int_equal(kinds.count, 5); /* boost_leak, eccentricity, battery_eol, centrifugal_pump,
                                        paris_crack */
  for (size_t i = 0; i < kinds.count; i++) {
    const char *why = NULL;
    if (!rc_kind_valid(kinds.kind[i], &why)) {
      fail_msg("%s: %s", kinds.kind[i]->name, why);
    }
    assert_ptr_equal(rc_kinds_find(&kinds, kinds.kind[i]->name), kinds.kind[i]);
  }
  assert_ptr_equal(rc_kinds_find(&kinds, "boost_leak"), &rc_kind_boost_leak);
  assert_null(rc_kinds_find(&kinds, "diesel"));
  assert_null(rc_kinds_find(&kinds, NULL));
  assert_non_null(rc_kind_find_key(&rc_kind_boost_leak, "operating_hours"));
  assert_true(rc_kind_find_key(&rc_kind_boost_leak, "operating_hours")->group_wide);
  assert_null(rc_kind_find_key(&rc_kind_boost_leak, "alpha_mean"));
}

/* A copy of the eccentricity table with one field broken, and what the
 * refusal must say. */
typedef struct {
  rc_kind_t kind;
  rc_kind_key_t keys[RC_KIND_MAX_KEYS];
  rc_kind_state_t states[RC_KIND_MAX_STATES];
  rc_kind_param_t params[RC_KIND_MAX_PARAMS];
} broken_t;

static void broken(int what, broken_t *b) {
  rc_kind_t *k = &b->kind;
  *k = rc_kind_eccentricity;
  k->name = "renamed"; /* not refused for its name unless the case says */
  memcpy(b->keys, k->key, k->keys * sizeof b->keys[0]);
  memcpy(b->states, k->state, k->states * sizeof b->states[0]);
  memcpy(b->params, k->param, k->params * sizeof b->params[0]);
  k->key = b->keys, k->state = b->states, k->param = b->params;
  switch (what) {
  case 0: k->name = ""; break;
  case 1: k->name = "a_name_of_twenty_four_ch"; break;
  case 2: k->delivers = ""; break;
  case 3: k->states = 0; break;
  case 4: k->states = RC_KIND_MAX_STATES + 1; break;
  case 5: k->block_bytes = RC_KIND_BLOCK_BYTES + 1; break;
  case 6: k->step = NULL; break;
  case 7: k->create = rc_kind_boost_leak.create; break; /* without destroy */
  case 8: b->keys[0].offset = k->block_bytes; break;    /* past the block */
  case 9: b->keys[1].name = b->keys[0].name; break;     /* two of one name */
  case 10: b->keys[0].lo = 2.0, b->keys[0].hi = 1.0; break;
  case 11: b->keys[0].offset = 3; break; /* not a double's alignment */
  case 12: k->name = NULL; break;
  case 13: k->summary = NULL; break;
  case 14: k->capacity_unit = NULL; break;
  case 15: k->delivers = NULL; break;
  case 16: k->block_bytes = 0; break;
  case 17: k->state = NULL; break;
  case 18: k->params = RC_KIND_MAX_PARAMS + 1; break;
  case 19: k->param = NULL; break;
  case 20: k->keys = RC_KIND_MAX_KEYS + 1; break;
  case 21: k->key = NULL; break;
  case 22: k->defaults = NULL; break;
  case 23: k->check = NULL; break;
  case 24: k->rating = NULL; break;
  case 25: k->capacity = NULL; break;
  case 26: k->new_capacity = NULL; break;
  case 27: k->worst_capacity = NULL; break;
  case 28: k->point_step = NULL; break;
  case 29: k->destroy = rc_kind_boost_leak.destroy; break; /* without create */
  case 30: b->keys[0].name = NULL; break;
  case 31: b->keys[0].name = ""; break;
  case 32: b->keys[0].unit = NULL; break;
  case 33: b->keys[0].meaning = NULL; break;
  case 34: b->keys[0].max_len = 0; break;
  case 35: b->keys[0].max_len = 2, b->keys[0].count_offset = 3; break;
  case 36: b->keys[0].max_len = 2, b->keys[0].count_offset = k->block_bytes; break;
  case 37: b->keys[0].lo = -1.0; break;
  case 38: b->states[0].label = NULL; break;
  case 39: b->states[0].unit = NULL; break;
  case 40: b->states[0].initial_offset = k->block_bytes; break;
  case 41: b->states[0].reading = (rc_reading_t)7; break;
  case 42: b->states[0].noise_offset = k->block_bytes; break;
  case 43: b->params[0].label = NULL; break;
  case 44: b->params[0].unit = NULL; break;
  case 45: b->params[0].mean_offset = k->block_bytes; break;
  case 46: b->params[0].sd_offset = k->block_bytes; break;
  case -1: break; /* the sound copy */
  default: b->keys[0].max_len = k->block_bytes; break; /* more values than the block holds */
  }
}

static void the_registry_refuses_unsound_tables_and_repeated_names(void **state) {
  (void)state;
  static const char *const needle[] = {
      "name",    "name",    "delivers", "states",   "states",   "block",    "lacks",
      "lacks",   "outside", "two keys", "limits",   "outside",  "name",     "summary",
      "unit",    "delivers", "block",   "states",   "parameters", "parameters", "keys",
      "keys",    "lacks",   "lacks",    "lacks",    "lacks",    "lacks",    "lacks",
      "lacks",   "lacks",   "name",     "name",     "unit",     "meaning",  "outside",
      "outside", "outside", "limits",   "state",    "state",    "state",    "state",
      "state",   "parameter", "parameter", "parameter", "parameter", "outside"};
  const int cases = (int)(sizeof needle / sizeof needle[0]);
  for (int c = 0; c < cases; c++) {
    static broken_t b;
    broken(c, &b);
    rc_kinds_t kinds;
    rc_kinds_builtin(&kinds);
    const char *why = NULL;
    assert_int_equal(rc_kinds_add(&kinds, &b.kind, &why), RC_E_INVALID_ARG);
    if (why == NULL || strstr(why, needle[c]) == NULL) {
      fail_msg("case %d: '%s' does not say '%s'", c, why ? why : "(none)", needle[c]);
    }
    assert_int_equal(kinds.count, 5); /* unchanged */
    assert_false(rc_kind_valid(&b.kind, NULL)); /* why may be NULL */
  }
  assert_false(rc_kind_valid(NULL, NULL));
  static broken_t fine;
  broken(-1, &fine);
  fine.kind.keys = 0, fine.kind.key = NULL; /* a kind without keys is sound */
  assert_true(rc_kind_valid(&fine.kind, NULL));
  assert_null(rc_kind_find_key(&fine.kind, "rated_power_kw"));
  assert_null(rc_kind_find_key(NULL, "rated_power_kw"));
  assert_null(rc_kind_find_key(&rc_kind_eccentricity, NULL));
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  const char *why = NULL;
  assert_int_equal(rc_kinds_add(&kinds, &rc_kind_eccentricity, &why), RC_E_INVALID_ARG);
  assert_non_null(strstr(why, "registered already"));
  assert_int_equal(rc_kinds_add(NULL, &rc_kind_eccentricity, &why), RC_E_INVALID_ARG);
  assert_int_equal(rc_kinds_add(&kinds, NULL, NULL), RC_E_INVALID_ARG);
  assert_null(rc_kinds_find(NULL, "boost_leak"));
  /* Full: 16 kinds of distinct names. */
  static rc_kind_t many[RC_KINDS_MAX];
  static char names[RC_KINDS_MAX][RC_KIND_NAME_MAX];
  for (size_t i = 0; kinds.count < RC_KINDS_MAX; i++) {
    many[i] = rc_kind_eccentricity;
    snprintf(names[i], sizeof names[i], "copy_%zu", i);
    many[i].name = names[i];
    assert_int_equal(rc_kinds_add(&kinds, &many[i], &why), RC_OK);
  }
  many[RC_KINDS_MAX - 1] = rc_kind_eccentricity;
  many[RC_KINDS_MAX - 1].name = "one_more";
  assert_int_equal(rc_kinds_add(&kinds, &many[RC_KINDS_MAX - 1], &why), RC_E_CAPACITY);
}

/* The boost leak's step over a group is exactly rc_engine_integrate over the
 * same vectors, and leaves the states alone when it fails; its point step is
 * RK4 with 4 substeps. */
static void the_boost_leak_step_is_the_leak_ode(void **state) {
  (void)state;
  enum { N = 16, UNITS = 2 };
  rc_system_t sys;
  rc_system_reference(&sys);
  const rc_kind_block_t *blocks[UNITS] = {&sys.unit[0].model, &sys.unit[1].model};
  void *work = rc_kind_boost_leak.create(blocks, UNITS, N);
  assert_non_null(work);
  double leak[UNITS][N], cp[UNITS][N], cn[UNITS][N], load[UNITS][N], frac[UNITS][N];
  double flat_leak[UNITS * N], flat_cp[UNITS * N], flat_cn[UNITS * N], flat_load[UNITS * N];
  unsigned char running[UNITS * N];
  rc_kind_step_t s = {.count = N, .units = UNITS, .running = {1, 0}};
  for (size_t k = 0; k < UNITS; k++) {
    for (size_t i = 0; i < N; i++) {
      leak[k][i] = flat_leak[k * N + i] = 1e-4 * (double)i;
      cp[k][i] = flat_cp[k * N + i] = 1.4e-12 * (1.0 + 0.01 * (double)i);
      cn[k][i] = flat_cn[k * N + i] = 1.2e-8;
      load[k][i] = flat_load[k * N + i] = k == 0 ? 60.0 : 0.0;
      frac[k][i] = k == 0 ? 1.0 : 0.0;
      running[k * N + i] = (unsigned char)(k == 0);
    }
    s.state[k][0] = leak[k];
    s.param[k][0] = cp[k];
    s.param[k][1] = cn[k];
    s.load[k] = load[k];
    s.fraction[k] = frac[k];
  }
  assert_int_equal(rc_kind_boost_leak.step(work, blocks, &s), RC_OK);
  const rc_engine_params_t both[UNITS] = {rc_boost_leak_get(blocks[0]).engine,
                                          rc_boost_leak_get(blocks[1]).engine};
  const rc_engine_params_t *e = &both[0];
  rc_engine_integrator_t *integ = rc_engine_integrator_create(both, UNITS, N);
  assert_non_null(integ);
  assert_int_equal(rc_engine_integrate(integ, flat_leak, flat_cp, flat_cn, flat_load, running,
                                       e->operating_hours * 3600.0, NULL),
                   RC_OK);
  for (size_t k = 0; k < UNITS; k++) {
    for (size_t i = 0; i < N; i++) {
      assert_true(leak[k][i] == flat_leak[k * N + i]);
    }
  }
  assert_true(leak[0][5] > 5e-4 && leak[1][5] == 5e-4); /* the running one grew */
  rc_engine_integrator_destroy(integ);
  /* The point step: RK4, 4 substeps, the unit alone. */
  double x = 1e-3, one = 1e-3;
  const double theta[2] = {1.4e-12, 1.2e-8};
  const double share = 80.0;
  const unsigned char on = 1;
  rc_kind_boost_leak.point_step(blocks[0], &x, theta, share, 1.0, 1);
  assert_int_equal(rc_engine_integrate_rk4(e, 1, &one, &theta[0], &theta[1], &share, &on, 1,
                                           e->operating_hours * 3600.0, 4),
                   RC_OK);
  assert_true(x == one && x > 1e-3);
  /* A rollout's cheaper integrator: RK4 with the substeps asked for. */
  double rk4[UNITS * N];
  for (size_t k = 0; k < UNITS; k++) {
    for (size_t i = 0; i < N; i++) {
      rk4[k * N + i] = leak[k][i];
    }
  }
  s.cheap_substeps = 3;
  assert_int_equal(rc_kind_boost_leak.step(work, blocks, &s), RC_OK);
  assert_int_equal(rc_engine_integrate_rk4(both, UNITS, rk4, flat_cp, flat_cn, flat_load, running,
                                           N, e->operating_hours * 3600.0, 3),
                   RC_OK);
  for (size_t k = 0; k < UNITS; k++) {
    for (size_t i = 0; i < N; i++) {
      assert_true(leak[k][i] == rk4[k * N + i]);
    }
  }
  s.cheap_substeps = 0;
  /* A workspace for no units or too many is refused; destroying none is fine. */
  assert_null(rc_kind_boost_leak.create(blocks, 0, N));
  assert_null(rc_kind_boost_leak.create(blocks, RC_KIND_MAX_GROUP_UNITS + 1, N));
  rc_kind_boost_leak.destroy(NULL);
  /* A mismatched set is refused and changes nothing. */
  s.count = N - 1;
  const double before = leak[0][3];
  assert_int_equal(rc_kind_boost_leak.step(work, blocks, &s), RC_E_SIZE_MISMATCH);
  assert_true(leak[0][3] == before);
  rc_kind_boost_leak.destroy(work);
}

/* The eccentricity's step is Eq. 17 with the chain's load and share. */
static void the_eccentricity_step_is_eq17(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  const rc_kind_block_t *blocks[2] = {&sys.unit[2].model, &sys.unit[3].model};
  double e[2][3] = {{2e-3, 0.5, 11.0}, {1e-5, 1.0, 2.0}};
  double alpha[2][3] = {{0.1, 0.11, 0.09}, {0.1, 0.1, 0.1}};
  double load[2][3] = {{20.0, 20.0, 0.0}, {20.0, 20.0, 40.0}};
  double frac[2][3] = {{0.5, 0.5, 0.0}, {0.5, 0.5, 1.0}};
  double want[2][3];
  rc_kind_step_t s = {.count = 3, .units = 2, .running = {1, 1}};
  for (size_t k = 0; k < 2; k++) {
    const rc_motor_params_t mp = rc_eccentricity_get(blocks[k]).motor;
    for (size_t i = 0; i < 3; i++) {
      want[k][i] = rc_motor_next_eccentricity(&mp, e[k][i], alpha[k][i], load[k][i], frac[k][i]);
    }
    s.state[k][0] = e[k];
    s.param[k][0] = alpha[k];
    s.load[k] = load[k];
    s.fraction[k] = frac[k];
  }
  assert_int_equal(rc_kind_eccentricity.step(NULL, blocks, &s), RC_OK);
  for (size_t k = 0; k < 2; k++) {
    for (size_t i = 0; i < 3; i++) {
      assert_true(e[k][i] == want[k][i]);
    }
  }
  assert_true(e[0][2] == 11.0); /* failed and unloaded: unchanged */
  const double failed_x = 10.0, fine = 9.99;
  assert_true(rc_kind_eccentricity.failed(blocks[0], &failed_x));
  assert_true(rc_kind_eccentricity.capacity(blocks[0], &failed_x) == 0.0);
  assert_true(rc_kind_eccentricity.capacity(blocks[0], &fine) == 35.0);
  assert_true(rc_kind_unit_wear(&rc_kind_eccentricity, blocks[0], &fine) == 0.999);
  assert_true(rc_kind_state_wear(&rc_kind_boost_leak, &sys.unit[0].model, 0, 0.005) == 0.5);
}

/* The kinds' checks refuse numbers their models cannot take. */
static void the_kinds_checks_find_what_breaks_a_model(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  const char *why = NULL;
  assert_true(rc_kind_boost_leak.check(&sys.unit[0].model, 16, 0.0, &why));
  assert_true(rc_kind_eccentricity.check(&sys.unit[2].model, 16, 70.0, &why));
  BOOST(sys.unit[0]).engine.boost_pressure_pa = 1e300;
  assert_false(rc_kind_boost_leak.check(&sys.unit[0].model, 16, 0.0, &why));
  assert_non_null(strstr(why, "leak ODE"));
  ECC(sys.unit[2]).alpha_mean = 1e3; /* past the limits: the check alone */
  ECC(sys.unit[2]).motor.growth_base = 10.0;
  ECC(sys.unit[2]).motor.failure_eccentricity = 1e300;
  assert_false(rc_kind_eccentricity.check(&sys.unit[2].model, 64, 1e6, &why));
  assert_non_null(strstr(why, "overflows"));
  rc_system_reference(&sys);
  assert_null(rc_kind_boost_leak.check_keys(&sys.unit[0].model, &why));
  BOOST(sys.unit[0]).engine.vibration_speed_rpm[3] = 10.0;
  assert_string_equal(rc_kind_boost_leak.check_keys(&sys.unit[0].model, &why),
                      "vibration_speed_rpm");
  assert_non_null(strstr(why, "strictly increasing"));
  const size_t rows[] = {0, RC_MAX_VIBRATION_POINTS + 1};
  for (size_t r = 0; r < 2; r++) {
    BOOST(sys.unit[1]).engine.vibration_points = rows[r];
    assert_string_equal(rc_kind_boost_leak.check_keys(&sys.unit[1].model, &why),
                        "vibration_speed_rpm");
    assert_non_null(strstr(why, "1 to 16 table rows"));
  }
}

/* A kind of the test's own: a unit that never wears, delivering its rating
 * on the shaft. Registered, it can describe a group, round-trip through the
 * dump and be planned with. */
typedef struct {
  double rated_kw, level, level_mean, level_sd, reading_sd;
} steady_t;
#define AT(m) offsetof(steady_t, m)
static const rc_kind_key_t steady_keys[] = {
    {"rated_power_kw", "kW", "its rating", RC_RANGE_POSITIVE, 1e-3, 1e6, 0, AT(rated_kw), 1, 0},
    {"level", "1", "a state that never moves", RC_RANGE_UNIT, 0.0, 1.0, 0, AT(level), 1, 0},
    {"level_mean", "1", "its parameter's prior", RC_RANGE_NONNEG, 0.0, 1.0, 0, AT(level_mean), 1,
     0},
    {"level_sd", "1", "its spread", RC_RANGE_NONNEG, 0.0, 1.0, 0, AT(level_sd), 1, 0},
    {"reading_sd", "1", "sensor noise", RC_RANGE_POSITIVE, 1e-9, 1.0, 0, AT(reading_sd), 1, 0},
};
static const rc_kind_state_t steady_states[] = {
    {"level", "1", AT(level), RC_READING_NORMAL, AT(reading_sd)}};
static const rc_kind_param_t steady_params[] = {{"p", "1", AT(level_mean), AT(level_sd)}};
static const steady_t *steady(const rc_kind_block_t *b) {
  return (const steady_t *)(const void *)b->bytes;
}
static void steady_defaults(rc_kind_block_t *b) {
  memset(b, 0, sizeof *b);
  *(steady_t *)(void *)b->bytes = (steady_t){30.0, 0.0, 0.5, 0.1, 0.01};
}
static int steady_check(const rc_kind_block_t *b, size_t steps, double max_load,
                        const char **why) {
  (void)b, (void)steps, (void)max_load, (void)why;
  return 1;
}
static double steady_rating(const rc_kind_block_t *b) { return steady(b)->rated_kw; }
static double steady_capacity(const rc_kind_block_t *b, const double *x) {
  (void)x;
  return steady(b)->rated_kw;
}
static double steady_bound(const rc_kind_block_t *b) { return steady(b)->rated_kw; }
static rc_status_t steady_step(void *w, const rc_kind_block_t *const *b, rc_kind_step_t *s) {
  (void)w, (void)b, (void)s;
  return RC_OK;
}
/* A metering variant: its level counts the energy it carried (load / 1e6
 * per step) and it has failed at level 1, so the chain's sharing shows. */
static int meter_failed(const rc_kind_block_t *b, const double *x) {
  (void)b;
  return x[0] >= 1.0;
}
static rc_status_t meter_step(void *w, const rc_kind_block_t *const *b, rc_kind_step_t *s) {
  (void)w, (void)b;
  for (size_t k = 0; k < s->units; k++) {
    for (size_t i = 0; i < s->count; i++) {
      s->state[k][0][i] += s->load[k][i] / 1e6;
    }
  }
  return RC_OK;
}
static void steady_point(const rc_kind_block_t *b, double *x, const double *t, double l, double f,
                         int r) {
  (void)b, (void)x, (void)t, (void)l, (void)f, (void)r;
}
static const rc_kind_t steady_kind = {
    .name = "steady",
    .summary = "a unit that never wears",
    .capacity_unit = "kW",
    .delivers = "shaft",
    .block_bytes = sizeof(steady_t),
    .states = 1,
    .state = steady_states,
    .params = 1,
    .param = steady_params,
    .keys = sizeof steady_keys / sizeof steady_keys[0],
    .key = steady_keys,
    .defaults = steady_defaults,
    .check = steady_check,
    .rating = steady_rating,
    .capacity = steady_capacity,
    .new_capacity = steady_bound,
    .worst_capacity = steady_bound,
    .step = steady_step,
    .point_step = steady_point,
};

static void a_registered_kind_describes_a_group_and_is_planned(void **state) {
  (void)state;
  static const char text[] = "[motor]\nkind = steady\nunits = S1, S2\nrated_power_kw = 40\n"
                             "[motor.S2]\nlevel = 0.25\n";
  rc_scenario_t s;
  rc_scenario_default(&s);
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_parse(&s, text, &err), RC_E_INVALID_ARG); /* not registered */
  assert_non_null(strstr(err.message, "unknown kind \"steady\": one of boost_leak, eccentricity, "
                                       "battery_eol, centrifugal_pump, paris_crack"));
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  const char *why = NULL;
  assert_int_equal(rc_kinds_add(&kinds, &steady_kind, &why), RC_OK);
  if (rc_scenario_parse_kinds(&s, text, &kinds, &err) != RC_OK) {
    fail_msg("line %d [%s] %s: %s", err.line, err.section, err.key, err.message);
  }
  const rc_system_t *sys = &s.system;
  assert_ptr_equal(sys->group[1].kind, &steady_kind);
  assert_int_equal(sys->group[1].stage, 0u);
  assert_true(steady(&sys->unit[2].model)->rated_kw == 40.0);
  assert_true(steady(&sys->unit[3].model)->level == 0.25);
  assert_int_equal(rc_scenario_validate(&s, &err), RC_OK);
  /* Its keys in the dump, which reads back (the scenario knows its kinds). */
  const size_t len = rc_scenario_dump(&s, NULL, 0);
  char *dumped = malloc(len + 1);
  assert_non_null(dumped);
  rc_scenario_dump(&s, dumped, len + 1);
  assert_non_null(strstr(dumped, "\nkind = steady\n"));
  assert_non_null(strstr(dumped, "\n[motor.S2]\nlevel = 0.25\n"));
  rc_scenario_t back;
  rc_scenario_default(&back);
  assert_int_equal(rc_scenario_parse_kinds(&back, dumped, &kinds, &err), RC_OK);
  assert_memory_equal(&back.system, &s.system, sizeof s.system);
  free(dumped);
  /* A key of another kind is refused with the kind named. */
  rc_scenario_t t = s;
  assert_int_equal(rc_scenario_parse_kinds(&t, "[motor]\nalpha_mean = 1\n", &kinds, &err),
                   RC_E_UNKNOWN_KEY);
  assert_non_null(strstr(err.message, "not a key of kind steady"));
  /* The chain: a steady motor group never falls short while it is rated
   * above the demand, and the planner answers. */
  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&s, &mission), RC_OK);
  fixture_set_t set;
  fixture_set(&set, sys, 20, 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, 3);
  assert_int_equal(rc_particles_sample_prior(&set.set, 20, sys, &rng), RC_OK);
  assert_true(set.set.state[3][0] == 0.25 && set.set.state[2][0] == 0.0);
  rc_powerchain_t *pc = rc_powerchain_create(sys, 20);
  assert_non_null(pc);
  const int standard = rc_system_standard(sys);
  assert_int_equal(rc_powerchain_transition(pc, &set.set, &set.set, (size_t)standard,
                                            &mission.demand[0]),
                   RC_OK);
  assert_true(set.set.state[3][0] == 0.25); /* it never moves */
  assert_true(rc_powerchain_group_always_meets(sys, 1, 3u, &mission.demand[0]));
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, 20);
  cfg.iterations = 100;
  cfg.rollout_particles = 20;
  const size_t bytes = 32u << 20;
  void *arena = malloc(bytes);
  assert_non_null(arena);
  const rc_model_t model = rc_powerchain_model(pc);
  rc_status_t st;
  rc_planner_t *planner = rc_planner_create(&cfg, &model, &model, arena, bytes, &st);
  assert_non_null(planner);
  static rc_plan_t plan;
  assert_int_equal(rc_planner_plan(planner, &set.set, &mission, 1, standard, &rng, &plan), RC_OK);
  assert_true(plan.chosen >= 0 && (size_t)plan.chosen < sys->configurations);
  free(arena);
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
}

/* A kind built while a program runs gives its defaults as data: a group of
 * it starts from a copy of that block, and a kind with neither is refused. */
static void a_kind_may_give_its_defaults_as_a_block(void **state) {
  (void)state;
  static rc_kind_block_t block;
  memset(&block, 0, sizeof block);
  *(steady_t *)(void *)block.bytes = (steady_t){12.0, 0.5, 0.5, 0.1, 0.01};
  rc_kind_t data = steady_kind;
  data.name = "steady_data";
  data.defaults = NULL;
  data.default_block = &block;
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  const char *why = NULL;
  assert_int_equal(rc_kinds_add(&kinds, &data, &why), RC_OK);
  rc_scenario_t s;
  rc_scenario_default(&s);
  rc_scenario_error_t err;
  static const char text[] = "[motor]\nkind = steady_data\nunits = S1, S2\n[motor.S2]\n"
                             "rated_power_kw = 40\n";
  if (rc_scenario_parse_kinds(&s, text, &kinds, &err) != RC_OK) {
    fail_msg("line %d [%s] %s: %s", err.line, err.section, err.key, err.message);
  }
  assert_true(steady(&s.system.unit[2].model)->rated_kw == 12.0);
  assert_true(steady(&s.system.unit[2].model)->level == 0.5);
  assert_true(steady(&s.system.unit[3].model)->rated_kw == 40.0);
  data.default_block = NULL;
  data.name = "steady_none";
  assert_int_equal(rc_kinds_add(&kinds, &data, &why), RC_E_INVALID_ARG);
  assert_non_null(strstr(why, "default block"));
}

/* The chain's sharing for a kind with failed() and no vectorised forms:
 * a failed unit carries nothing and its share goes to the others. */
static void a_failed_unit_of_any_kind_hands_its_share_on(void **state) {
  (void)state;
  rc_kind_t meter = steady_kind;
  meter.name = "meter";
  meter.failed = meter_failed;
  meter.step = meter_step;
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  const char *why = NULL;
  assert_int_equal(rc_kinds_add(&kinds, &meter, &why), RC_OK);
  rc_scenario_t s;
  rc_scenario_default(&s);
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_parse_kinds(&s, "[motor]\nkind = meter\nunits = S1, S2\n"
                                               "rated_power_kw = 40\n",
                                           &kinds, &err),
                   RC_OK);
  const rc_system_t *sys = &s.system;
  rc_mission_t mission;
  assert_int_equal(rc_scenario_mission(&s, &mission), RC_OK);
  const double p_kw = mission.demand[0].stage[0];
  fixture_set_t set;
  fixture_set(&set, sys, 4, 4);
  for (size_t i = 0; i < 4; i++) {
    set.set.state[2][i] = i % 2 ? 1.0 : 0.0; /* S1 failed in particles 1 and 3 */
    set.set.state[3][i] = 0.0;
  }
  rc_powerchain_t *pc = rc_powerchain_create(sys, 4);
  assert_non_null(pc);
  const size_t standard = (size_t)rc_system_standard(sys);
  assert_int_equal(rc_powerchain_transition(pc, &set.set, &set.set, standard, &mission.demand[0]),
                   RC_OK);
  for (size_t i = 0; i < 4; i++) {
    if (i % 2) {
      assert_true(set.set.state[2][i] == 1.0);            /* failed: carried nothing */
      assert_true(set.set.state[3][i] == p_kw / 1e6);     /* S2 alone */
    } else {
      assert_true(set.set.state[2][i] == 0.5 * p_kw / 1e6); /* equal ratings: halves */
      assert_true(set.set.state[3][i] == 0.5 * p_kw / 1e6);
    }
  }
  rc_powerchain_destroy(pc);
  fixture_set_free(&set);
}

/* docs/scenario.md's kind tables come from this function. */
static void a_kinds_key_table_is_printed_from_its_table(void **state) {
  (void)state;
  assert_int_equal(rc_scenario_kind_keys_markdown(NULL, NULL, 0), 0);
  const size_t len = rc_scenario_kind_keys_markdown(&rc_kind_boost_leak, NULL, 0);
  assert_true(len > 1000);
  char *text = malloc(len + 1);
  assert_non_null(text);
  assert_int_equal(rc_scenario_kind_keys_markdown(&rc_kind_boost_leak, text, len + 1), len);
  assert_int_equal(strlen(text), len);
  assert_non_null(strstr(text, "| `rated_power_kw` | kW | `108` | > 0 | 0.001 to 1000000 | "));
  assert_non_null(strstr(text, "| `vibration_speed_rpm` | rpm | `0, 800, 1000, 1800, 2000, 2500` |"));
  assert_non_null(strstr(text, "(group only) |\n"));
  assert_non_null(strstr(text, "| `kind` | name | `boost_leak` |"));
  assert_non_null(strstr(text, "| `delivers` | name | `electrical` |"));
  assert_non_null(strstr(text, "| `min_on_steps` | steps | `0` | a whole number from 0 to 64 | - |"));
  char small[32];
  assert_int_equal(rc_scenario_kind_keys_markdown(&rc_kind_boost_leak, small, sizeof small), len);
  assert_int_equal(strlen(small), sizeof small - 1); /* cut, terminated */
  free(text);
}

/* rc_parallel_create: the power chain's factory, refused arguments and a
 * failed create release what it made. */
static void the_power_chain_factory_refuses_what_it_cannot_build(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, 20);
  cfg.iterations = 50;
  const size_t bytes = 8u << 20;
  void *arena = malloc(bytes);
  assert_non_null(arena);
  rc_status_t st = RC_OK;
  assert_null(rc_parallel_create(&cfg, 1, NULL, RC_INTEGRATOR_CVODE, 4, arena, bytes, &st));
  assert_int_equal(st, RC_E_INVALID_ARG);
  assert_null(rc_parallel_create(&cfg, 1, NULL, RC_INTEGRATOR_CVODE, 4, arena, bytes, NULL));
  assert_null(rc_parallel_create(&cfg, 0, &sys, RC_INTEGRATOR_CVODE, 4, arena, bytes, &st));
  assert_int_equal(st, RC_E_INVALID_ARG); /* and its context is freed (ASan sees a leak else) */
  assert_null(rc_parallel_create(&cfg, 1, &sys, RC_INTEGRATOR_RK4, 0, arena, bytes, &st));
  assert_int_equal(st, RC_E_NO_MEMORY); /* the rollouts' integrator refused: no workspace */
  rc_parallel_t *par = rc_parallel_create(&cfg, 1, &sys, RC_INTEGRATOR_RK4, 4, arena, bytes, &st);
  assert_non_null(par);
  assert_int_equal(st, RC_OK);
  rc_parallel_destroy(par);
  free(arena);
}

/* The chain refuses a workspace or a step it cannot make, whatever the kind. */
static void the_chain_refuses_bad_workspaces_and_steps(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  assert_null(rc_powerchain_create(NULL, 4));
  assert_null(rc_powerchain_create(&sys, 0));
  assert_null(rc_powerchain_create(&sys, RC_MAX_PARTICLES + 1));
  rc_system_t bad = sys;
  bad.groups = 0;
  assert_null(rc_powerchain_create(&bad, 4));
  bad.groups = RC_MAX_GROUPS + 1;
  assert_null(rc_powerchain_create(&bad, 4));
  bad = sys;
  bad.state_dim = RC_MAX_STATE_DIM + 1;
  assert_null(rc_powerchain_create(&bad, 4));
  rc_powerchain_t *pc = rc_powerchain_create(&sys, 4);
  assert_non_null(pc);
  fixture_set_t set, small;
  fixture_set(&set, &sys, 4, 4);
  fixture_set(&small, &sys, 4, 3);
  const rc_demand_t d = rc_chain_demand(&sys, 30.0);
  const rc_demand_t nan_demand = {.stage = {NAN, 1.0}};
  assert_int_equal(rc_powerchain_step_group(NULL, &set.set, 0, 1u, &d), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, NULL, 0, 1u, &d), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, &set.set, 0, 1u, &nan_demand), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, &set.set, 2, 1u, &d), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, &set.set, 0, 0u, &d), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, &set.set, 0, 4u, &d), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, &small.set, 0, 1u, &d), RC_E_SIZE_MISMATCH);
  assert_int_equal(rc_powerchain_step_group(pc, &set.set, 1, 3u, &d), RC_OK);
  assert_int_equal(rc_powerchain_transition(pc, &small.set, &set.set, 8, &d), RC_E_SIZE_MISMATCH);
  assert_int_equal(rc_powerchain_transition(pc, &set.set, &set.set, 99, &d), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_transition(NULL, &set.set, &set.set, 8, &d), RC_E_INVALID_ARG);
  rc_powerchain_destroy(pc);
  rc_powerchain_destroy(NULL);
  fixture_set_free(&set);
  fixture_set_free(&small);
}

/* `delivers` in a group section: once, a known stage, not in a unit
 * section; and a system whose kinds have more state dimensions than a set
 * may hold is refused with the reason. */
static void a_stage_and_the_dimensions_are_checked_when_read(void **state) {
  (void)state;
  rc_scenario_t s;
  rc_scenario_default(&s);
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_parse(&s, "[motor]\ndelivers = shaft\ndelivers = shaft\n", &err),
                   RC_E_PARSE);
  assert_non_null(strstr(err.message, "given twice"));
  assert_int_equal(rc_scenario_parse(&s, "[motor]\ndelivers = water\n", &err), RC_E_INVALID_ARG);
  assert_non_null(strstr(err.message, "no such stage (it has shaft, electrical)"));
  assert_int_equal(rc_scenario_parse(&s, "[motor.M2]\ndelivers = shaft\n", &err),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(err.message, "belongs to the group"));
  /* A stage alone keeps the layout: the same 9 configurations. */
  assert_int_equal(rc_scenario_parse(&s, "[motor]\ndelivers = electrical\n", &err), RC_OK);
  assert_int_equal(s.system.group[1].stage, 1u);
  assert_int_equal(s.system.configurations, 9);
  /* Four states a unit, nine units: 36 state dimensions, more than 32. */
  static rc_kind_state_t four[4];
  for (size_t d = 0; d < 4; d++) {
    four[d] = steady_states[0];
  }
  rc_kind_t wide = steady_kind;
  wide.name = "wide";
  wide.states = 4;
  wide.state = four;
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  const char *why = NULL;
  assert_int_equal(rc_kinds_add(&kinds, &wide, &why), RC_OK);
  rc_scenario_default(&s);
  assert_int_equal(rc_scenario_parse_kinds(&s,
                                           "[system]\ngroups = a, b, c\n"
                                           "[a]\nkind = wide\nunits = A1, A2, A3\n"
                                           "[b]\nkind = wide\nunits = B1, B2, B3\n"
                                           "[c]\nkind = wide\nunits = C1, C2, C3\n",
                                           &kinds, &err),
                   RC_E_INVALID_ARG);
  assert_non_null(strstr(err.message, "more than 32 state"));
  assert_string_equal(err.section, "system");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_built_in_tables_are_sound),
      cmocka_unit_test(the_registry_refuses_unsound_tables_and_repeated_names),
      cmocka_unit_test(the_boost_leak_step_is_the_leak_ode),
      cmocka_unit_test(the_eccentricity_step_is_eq17),
      cmocka_unit_test(the_kinds_checks_find_what_breaks_a_model),
      cmocka_unit_test(a_registered_kind_describes_a_group_and_is_planned),
      cmocka_unit_test(a_failed_unit_of_any_kind_hands_its_share_on),
      cmocka_unit_test(a_kinds_key_table_is_printed_from_its_table),
      cmocka_unit_test(a_kind_may_give_its_defaults_as_a_block),
      cmocka_unit_test(the_power_chain_factory_refuses_what_it_cannot_build),
      cmocka_unit_test(the_chain_refuses_bad_workspaces_and_steps),
      cmocka_unit_test(a_stage_and_the_dimensions_are_checked_when_read),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
