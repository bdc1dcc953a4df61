/* Shared by the planner tests (test_planner.c, test_parallel.c): the default
 * scenario with PARTICLES prior particles, a tree workspace and an arena, and
 * the checks both make. Include after unit.h. */
#ifndef RECONF_TESTS_PLANNER_FIXTURE_H
#define RECONF_TESTS_PLANNER_FIXTURE_H

#include <stdlib.h>

#include "reconf/reconf.h"

#define PARTICLES 40

typedef struct {
  rc_scenario_t scenario;
  rc_mission_t mission;
  rc_propulsion_t *prop;
  void *root_mem;
  rc_particles_t root;
  void *arena;
  size_t arena_size;
} fixture_t;

/* The default scenario's prior particles (seed 11) and a 16 MiB arena. */
static inline int setup(void **state) {
  fixture_t *f = calloc(1, sizeof *f);
  assert_non_null(f);
  rc_scenario_default(&f->scenario);
  assert_int_equal(rc_scenario_mission(&f->scenario, &f->mission), RC_OK);
  f->prop = rc_propulsion_create(&f->scenario.propulsion, PARTICLES);
  assert_non_null(f->prop);
  f->root_mem = malloc(rc_particles_bytes(PARTICLES));
  assert_int_equal(
      rc_particles_init(&f->root, PARTICLES, f->root_mem, rc_particles_bytes(PARTICLES)), RC_OK);
  rc_rng_t rng;
  rc_rng_seed(&rng, 11);
  assert_int_equal(rc_particles_sample_prior(&f->root, PARTICLES, f->scenario.initial_state,
                                             &f->scenario.priors, &rng),
                   RC_OK);
  f->arena_size = 16u << 20;
  f->arena = malloc(f->arena_size);
  assert_non_null(f->arena);
  *state = f;
  return 0;
}

static inline int teardown(void **state) {
  fixture_t *f = *state;
  rc_propulsion_destroy(f->prop);
  free(f->root_mem);
  free(f->arena);
  free(f);
  return 0;
}

/* The root after `steps` steps of the standard configuration: degraded
 * enough that the last steps carry real risk. */
static inline void advance_standard(fixture_t *f, size_t steps) {
  for (size_t t = 0; t < steps; t++) {
    assert_int_equal(rc_propulsion_transition(f->prop, &f->root, &f->root,
                                              rc_configuration_standard(), &f->mission.demand[t]),
                     RC_OK);
  }
}

/* Two answers of the same search: plan, risks, the search's value, effort. */
static inline void assert_same_plan(const rc_plan_t *a, const rc_plan_t *b) {
  assert_int_equal(rc_configuration_index(a->chosen), rc_configuration_index(b->chosen));
  assert_int_equal(a->steps, b->steps);
  for (size_t k = 0; k < a->steps; k++) {
    assert_int_equal(rc_configuration_index(a->plan[k]), rc_configuration_index(b->plan[k]));
    assert_true(a->predicted_risk[k] == b->predicted_risk[k]);
  }
  assert_true(a->search_return == b->search_return);
  assert_int_equal(a->stats.iterations, b->stats.iterations);
  assert_int_equal(a->stats.nodes, b->stats.nodes);
}

#endif
