/* Shared by the unit tests that need systems other than the reference
 * vessel: build an rc_system_t in code from the reference (rc_system_reference)
 * by editing its groups and units, then rc_system_layout; and particle sets
 * that own their memory. Include after unit.h. */
#ifndef RECONF_TESTS_SYSTEM_FIXTURE_H
#define RECONF_TESTS_SYSTEM_FIXTURE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/kinds_builtin.h"
#include "reconf/particles.h"
#include "reconf/system.h"

/* A built-in unit's numbers by name: BOOST(sys.unit[0]).engine.rated_power_kw,
 * ECC(sys.unit[2]).alpha_mean (the caller knows the unit's kind). A cast
 * into the block, which the tests compile with -fno-strict-aliasing for
 * (tests/CMakeLists.txt); programs copy blocks (rc_boost_leak_get, ...). */
#define BOOST(unit) (*(rc_boost_leak_t *)(void *)(unit).model.bytes)
#define ECC(unit) (*(rc_eccentricity_t *)(void *)(unit).model.bytes)

/* Every boost_leak unit of `sys` on the CVODE leak integrator: the tests
 * that pin today's bits (golden checksums) pin CVODE's, the reference
 * integrator, whatever the library's default. */
static inline void fixture_leaks_on_cvode(rc_system_t *sys) {
  for (size_t u = 0; u < sys->units; u++) {
    if (rc_system_unit_kind(sys, u) == &rc_kind_boost_leak) {
      BOOST(sys->unit[u]).engine.integrator = RC_LEAK_INTEGRATOR_CVODE;
    }
  }
}

/* One group of a system to build: its name and kind, its units' names, and
 * optionally their rated powers (0: the template unit's). */
typedef struct {
  const char *name;
  const rc_kind_t *kind;
  size_t units;
  const char *unit[RC_MAX_GROUP_UNITS];
  double rated_kw[RC_MAX_GROUP_UNITS];
} fixture_group_t;

/* The reference unit a new unit of `kind` at position `k` of its group
 * copies: the k-th unit of the reference's group of that kind (E1, E2 / M1,
 * M2), the group's first unit past its end. */
static inline rc_unit_t fixture_template_unit(const rc_kind_t *kind, size_t k) {
  rc_system_t ref;
  rc_system_reference(&ref);
  for (size_t g = 0; g < ref.groups; g++) {
    if (ref.group[g].kind == kind) {
      const size_t at = k < ref.group[g].units ? k : 0;
      return ref.unit[ref.group[g].first_unit + at];
    }
  }
  fail_msg("the reference has no group of kind %s", kind->name);
  return ref.unit[0];
}

/* Build `sys`: the reference's electrical chain and every unit's values
 * from fixture_template_unit, groups and units as in `spec`, laid out with
 * every combination as its configurations. Fails the test when the layout
 * is refused. */
static inline void fixture_build(rc_system_t *sys, size_t groups, const fixture_group_t *spec) {
  rc_system_reference(sys);
  assert_true(groups >= 1 && groups <= RC_MAX_GROUPS);
  sys->groups = groups;
  size_t u = 0;
  for (size_t g = 0; g < groups; g++) {
    rc_group_t *group = &sys->group[g];
    memset(group->name, 0, sizeof group->name);
    snprintf(group->name, sizeof group->name, "%s", spec[g].name);
    group->kind = spec[g].kind;
    const int stage = rc_system_find_stage(sys, spec[g].kind->delivers); /* its kind's */
    assert_true(stage >= 0);
    group->stage = (size_t)stage;
    group->first_unit = u;
    group->units = spec[g].units;
    for (size_t k = 0; k < spec[g].units; k++, u++) {
      assert_true(u < RC_MAX_UNITS);
      rc_unit_t unit = fixture_template_unit(spec[g].kind, k);
      memset(unit.name, 0, sizeof unit.name);
      snprintf(unit.name, sizeof unit.name, "%s", spec[g].unit[k]);
      unit.group = g;
      if (spec[g].rated_kw[k] > 0.0) {
        if (spec[g].kind == &rc_kind_boost_leak) {
          BOOST(unit).engine.rated_power_kw = spec[g].rated_kw[k];
        } else {
          ECC(unit).motor.rated_power_kw = spec[g].rated_kw[k];
        }
      }
      sys->unit[u] = unit;
    }
  }
  sys->units = u;
  memset(sys->maintenance, 0, sizeof sys->maintenance);
  const char *why = NULL;
  if (rc_system_layout(sys, &why) != RC_OK) {
    fail_msg("rc_system_layout: %s", why ? why : "(no reason)");
  }
}

/* Three gensets G1, G2 (108 kW) and G3 (60 kW) feeding two motors M1, M2
 * (35 kW): the three-genset example, 7 x 3 = 21 configurations. */
static inline void fixture_three_gensets(rc_system_t *sys) {
  const fixture_group_t spec[2] = {
      {.name = "generator",
       .kind = &rc_kind_boost_leak,
       .units = 3,
       .unit = {"G1", "G2", "G3"},
       .rated_kw = {0.0, 0.0, 60.0}},
      {.name = "motor", .kind = &rc_kind_eccentricity, .units = 2, .unit = {"M1", "M2"}},
  };
  fixture_build(sys, 2, spec);
}

/* The reference's engines E1, E2 with three motors M1, M2 (35 kW), M3
 * (20 kW): 3 x 7 = 21 configurations. */
static inline void fixture_three_motors(rc_system_t *sys) {
  const fixture_group_t spec[2] = {
      {.name = "engine", .kind = &rc_kind_boost_leak, .units = 2, .unit = {"E1", "E2"}},
      {.name = "motor",
       .kind = &rc_kind_eccentricity,
       .units = 3,
       .unit = {"M1", "M2", "M3"},
       .rated_kw = {0.0, 0.0, 20.0}},
  };
  fixture_build(sys, 2, spec);
}

/* The index of the configuration named `name` (e.g. "G1+G3/M2"); fails the
 * test when it is not in the list. */
static inline size_t fixture_config(const rc_system_t *sys, const char *name) {
  int index = -1;
  if (rc_system_configuration_parse(sys, name, &index) != RC_OK || index < 0) {
    fail_msg("no configuration %s", name);
    return 0; /* not reached; says so to the compiler, which cannot see that */
  }
  return (size_t)index;
}

/* A particle set that owns its memory. */
typedef struct {
  void *mem;
  rc_particles_t set;
} fixture_set_t;

/* A set of `capacity` particles of `sys`'s dimensions, `count` in use, every
 * state and parameter 0 and equal weights. */
static inline void fixture_set(fixture_set_t *o, const rc_system_t *sys, size_t capacity,
                               size_t count) {
  const size_t bytes = rc_particles_bytes(sys, capacity);
  o->mem = malloc(bytes);
  assert_non_null(o->mem);
  assert_int_equal(rc_particles_init(&o->set, sys, capacity, o->mem, bytes), RC_OK);
  assert_int_equal(o->set.state_dim, sys->state_dim);
  assert_int_equal(o->set.param_dim, sys->param_dim);
  o->set.count = count;
  for (size_t i = 0; i < capacity; i++) {
    for (size_t d = 0; d < sys->state_dim; d++) {
      o->set.state[d][i] = 0.0;
    }
    for (size_t d = 0; d < sys->param_dim; d++) {
      o->set.param[d][i] = 0.0;
    }
    o->set.weight[i] = count ? 1.0 / (double)count : 0.0;
  }
}

static inline void fixture_set_free(fixture_set_t *o) {
  free(o->mem);
  o->mem = NULL;
}

/* A mixing checksum of a set's states and parameters, for bit-for-bit
 * comparisons with numbers recorded from an earlier build: the sum over
 * particles of every state and parameter times (1 + its dimension). */
static inline double fixture_checksum(const rc_particles_t *s) {
  double sum = 0.0;
  for (size_t i = 0; i < s->count; i++) {
    for (size_t d = 0; d < s->state_dim; d++) {
      sum += s->state[d][i] * (1.0 + (double)d);
    }
    for (size_t d = 0; d < s->param_dim; d++) {
      sum += s->param[d][i] * (1.0 + (double)d);
    }
  }
  return sum;
}

#endif
