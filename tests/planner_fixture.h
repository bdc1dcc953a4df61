/* Shared by the planner tests (test_planner.c, test_parallel.c): a system
 * (the reference, or a multi-unit one) with PARTICLES prior particles, a
 * tree workspace and an arena, and the checks both make. Include after
 * unit.h. */
#ifndef RECONF_TESTS_PLANNER_FIXTURE_H
#define RECONF_TESTS_PLANNER_FIXTURE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/reconf.h"
#include "system_fixture.h"

#define PARTICLES 40

typedef struct {
  rc_scenario_t scenario;
  rc_mission_t mission;
  rc_powerchain_t *prop;
  rc_model_t model;
  void *root_mem;
  rc_particles_t root;
  void *arena;
  size_t arena_size;
} fixture_t;

/* Workspace and prior particles (seed 11) for the fixture's system. */
static inline void fixture_prepare(fixture_t *f) {
  const rc_system_t *sys = &f->scenario.system;
  assert_int_equal(rc_scenario_mission(&f->scenario, &f->mission), RC_OK);
  rc_powerchain_destroy(f->prop);
  f->prop = rc_powerchain_create(sys, PARTICLES);
  assert_non_null(f->prop);
  f->model = rc_powerchain_model(f->prop);
  free(f->root_mem);
  f->root_mem = malloc(rc_particles_bytes(sys, PARTICLES));
  assert_int_equal(
      rc_particles_init(&f->root, sys, PARTICLES, f->root_mem, rc_particles_bytes(sys, PARTICLES)),
      RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, 11);
  assert_int_equal(rc_particles_sample_prior(&f->root, PARTICLES, sys, &rng), RC_OK);
}

/* The default scenario and a 16 MiB arena. */
static inline int setup(void **state) {
  fixture_t *f = calloc(1, sizeof *f);
  assert_non_null(f);
  rc_scenario_default(&f->scenario);
  fixture_prepare(f);
  f->arena_size = 16u << 20;
  f->arena = malloc(f->arena_size);
  assert_non_null(f->arena);
  *state = f;
  return 0;
}

static inline int teardown(void **state) {
  fixture_t *f = *state;
  rc_powerchain_destroy(f->prop);
  free(f->root_mem);
  free(f->arena);
  free(f);
  return 0;
}

/* Three gensets (G1, G2 of 108 kW, G3 of 60 kW) and two motors on the
 * reference mission (tests/system_fixture.h). */
static inline void use_three_gensets(fixture_t *f) {
  fixture_three_gensets(&f->scenario.system);
  assert_int_equal(f->scenario.system.configurations, 21);
  fixture_prepare(f);
}

/* The root after `steps` steps of the standard configuration (or the
 * system's fallback where that is not allowed): degraded enough that the
 * last steps carry real risk. */
static inline void advance_standard(fixture_t *f, size_t steps) {
  for (size_t t = 0; t < steps; t++) {
    const int c = rc_system_fallback(&f->scenario.system, t);
    assert_true(c >= 0);
    assert_int_equal(
        rc_powerchain_transition(f->prop, &f->root, &f->root, (size_t)c, &f->mission.demand[t]),
        RC_OK);
  }
}

/* The summed risk (or failure probability, plus change penalties) of a
 * whole plan from step `start` (previous: the configuration before it, -1
 * none), replayed from scratch with the power chain. */
static inline double replay_loss(fixture_t *f, const int *plan, size_t start, int previous,
                          int mission_success, double penalty) {
  const rc_system_t *sys = &f->scenario.system;
  const size_t bytes = rc_particles_bytes(sys, PARTICLES);
  void *mem = malloc(bytes);
  rc_particles_t set;
  assert_int_equal(rc_particles_init(&set, sys, PARTICLES, mem, bytes), RC_OK);
  assert_int_equal(rc_particles_copy(&set, &f->root), RC_OK);
  unsigned char ever[PARTICLES] = {0};
  double loss = 0.0;
  for (size_t t = start; t < f->mission.steps; t++) {
    const int a = plan[t - start];
    assert_int_equal(
        rc_powerchain_transition(f->prop, &set, &set, (size_t)a, &f->mission.demand[t]), RC_OK);
    for (size_t i = 0; i < PARTICLES; i++) {
      const int s = rc_powerchain_is_short(sys, &set, i, (size_t)a, &f->mission.demand[t]);
      loss += (mission_success ? s && !ever[i] : s) * set.weight[i];
      ever[i] |= (unsigned char)s;
    }
    loss += previous >= 0 && a != previous ? penalty : 0.0;
    previous = a;
  }
  free(mem);
  return loss;
}

/* Two answers of the same search: plan, risks, the search's value, effort. */
static inline void assert_same_plan(const rc_plan_t *a, const rc_plan_t *b) {
  assert_int_equal(a->chosen, b->chosen);
  assert_int_equal(a->steps, b->steps);
  for (size_t k = 0; k < a->steps; k++) {
    assert_int_equal(a->plan[k], b->plan[k]);
    assert_true(a->predicted_risk[k] == b->predicted_risk[k]);
  }
  assert_true(a->search_return == b->search_return);
  assert_int_equal(a->stats.iterations, b->stats.iterations);
  assert_int_equal(a->stats.nodes, b->stats.nodes);
}

#endif
