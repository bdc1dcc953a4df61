/* The system description (reconf/system.h) on its own: the kind names, the
 * layout's refusals with their reasons, restricting the list, looking up
 * units, groups and configurations, configuration names cut to the room
 * given, the particle dimensions' labels and what the fingerprint covers.
 * The reference system and the scenario parser's use of these are tested
 * in tests/test_scenario.c. */
#include "unit.h"

#include <string.h>

#include "reconf/system.h"

static void the_reference_is_built_from_the_kinds_defaults(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  assert_ptr_equal(sys.group[0].kind, &rc_kind_boost_leak);
  assert_ptr_equal(sys.group[1].kind, &rc_kind_eccentricity);
  assert_int_equal(sys.group[0].stage, 1u);
  assert_int_equal(sys.group[1].stage, 0u);
  /* Eq. 19: E1, E2 without a leak; M1 2e-3 (the kind's default), M2 1e-5. */
  const double eq19[] = {0.0, 0.0, 2e-3, 1e-5};
  for (size_t u = 0; u < sys.units; u++) {
    assert_true(rc_system_initial_state(&sys, u, 0) == eq19[u]);
  }
  /* Eq. 21's priors, by parameter. */
  assert_true(rc_system_prior(&sys, 0, 0).mean == 1.4e-12 && rc_system_prior(&sys, 0, 0).sd == 2e-13);
  assert_true(rc_system_prior(&sys, 1, 1).mean == 1.2e-8 && rc_system_prior(&sys, 1, 1).sd == 2e-9);
  assert_true(rc_system_prior(&sys, 3, 0).mean == 0.1 && rc_system_prior(&sys, 3, 0).sd == 3e-3);
  char label[64];
  assert_string_equal(rc_system_dim_label(&sys, 1, 3, label, sizeof label), "M2 eccentricity");
  assert_string_equal(rc_system_dim_label(&sys, 0, 3, label, sizeof label), "E2 c_n");
  assert_string_equal(rc_system_dim_label(&sys, 0, 5, label, sizeof label), "M2 alpha");
  assert_string_equal(rc_system_dim_label(&sys, 0, 6, label, sizeof label), "?");
}

/* Each layout the library cannot number is refused with its reason. */
static void layouts_that_cannot_be_numbered_are_refused_with_the_reason(void **state) {
  (void)state;
  const char *why = NULL;
  assert_int_equal(rc_system_layout(NULL, &why), RC_E_INVALID_ARG);
  assert_non_null(strstr(why, "1 to 4 groups"));
  const struct {
    int change;
    const char *needle;
  } bad[] = {
      {0, "1 to 4 groups"}, {1, "1 to 4 groups"},    {2, "1 to 8 units"},
      {3, "1 to 8 units"},  {4, "without a kind"}, {5, "more than 16 units"},
      {6, "more than 1024 configurations"},
  };
  for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
    rc_system_t sys;
    rc_system_reference(&sys);
    switch (bad[b].change) {
    case 0: sys.groups = 0; break;
    case 1: sys.groups = RC_MAX_GROUPS + 1; break;
    case 2: sys.group[1].units = 0; break;
    case 3: sys.group[1].units = RC_MAX_GROUP_UNITS + 1; break;
    case 4: sys.group[1].kind = NULL; break;
    case 5: /* 8 + 8 + 1 units in three groups */
      sys.groups = 3, sys.group[0].units = sys.group[1].units = 8, sys.group[2].units = 1;
      sys.group[2].kind = &rc_kind_eccentricity;
      break;
    default: /* 255 x 7 combinations */
      sys.group[0].units = 8, sys.group[1].units = 3;
      break;
    }
    why = NULL;
    assert_int_equal(rc_system_layout(&sys, &why), RC_E_INVALID_ARG);
    if (why == NULL || strstr(why, bad[b].needle) == NULL) {
      fail_msg("case %zu: '%s' does not say '%s'", b, why ? why : "(none)", bad[b].needle);
    }
    assert_int_equal(rc_system_layout(&sys, NULL), RC_E_INVALID_ARG); /* no reason asked */
  }
}

/* Restricting keeps the chosen configurations in order, zeroes the rest of
 * the list, and refuses to leave none. */
static void restricting_keeps_the_chosen_in_order_and_never_none(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  const rc_system_t before = sys;
  unsigned char keep[RC_MAX_CONFIGURATIONS] = {0};
  assert_int_equal(rc_system_restrict(&sys, keep), RC_E_INVALID_ARG);
  assert_int_equal(rc_system_restrict(NULL, keep), RC_E_INVALID_ARG);
  assert_int_equal(rc_system_restrict(&sys, NULL), RC_E_INVALID_ARG);
  assert_memory_equal(&sys, &before, sizeof sys);
  keep[2] = keep[7] = 1;
  assert_int_equal(rc_system_restrict(&sys, keep), RC_OK);
  assert_int_equal(sys.configurations, 2);
  assert_memory_equal(&sys.configuration[0], &before.configuration[2], sizeof sys.configuration[0]);
  assert_memory_equal(&sys.configuration[1], &before.configuration[7], sizeof sys.configuration[0]);
  const rc_configuration_t zero = {{0}};
  assert_memory_equal(&sys.configuration[2], &zero, sizeof zero);
  /* a configuration no longer in the list is well-formed but not found */
  int c = -5;
  char name[RC_CONFIGURATION_NAME_MAX];
  rc_system_configuration_name(&before, 0, name, sizeof name);
  assert_int_equal(rc_system_configuration_parse(&sys, name, &c), RC_E_NOT_FOUND);
  assert_int_equal(c, -5);
  assert_int_equal(rc_system_standard(&sys), -1);
}

static void lookups_of_nothing_find_nothing(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  assert_int_equal(rc_system_find_unit(&sys, "M2"), 3);
  assert_int_equal(rc_system_find_unit(NULL, "M2"), -1);
  assert_int_equal(rc_system_find_unit(&sys, NULL), -1);
  assert_int_equal(rc_system_find_group(&sys, "motor"), 1);
  assert_int_equal(rc_system_find_group(&sys, "pump"), -1);
  assert_int_equal(rc_system_find_group(NULL, "motor"), -1);
  assert_int_equal(rc_system_find_group(&sys, NULL), -1);
  rc_configuration_t cfg = sys.configuration[4];
  assert_int_equal(rc_system_configuration_index(&sys, &cfg), 4);
  assert_int_equal(rc_system_configuration_index(NULL, &cfg), -1);
  assert_int_equal(rc_system_configuration_index(&sys, NULL), -1);
  assert_false(rc_system_allowed(NULL, 0, 0));
  assert_false(rc_system_allowed(&sys, sys.configurations, 0));
  assert_false(rc_system_allowed(&sys, 0, RC_MAX_STEPS));
  assert_true(rc_system_allowed(&sys, 0, RC_MAX_STEPS - 1));
}

/* A name is cut to the room given, NUL-terminated; past the list it is
 * "none". */
static void configuration_names_are_cut_to_the_room_given(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  const int standard = rc_system_standard(&sys);
  char full[RC_CONFIGURATION_NAME_MAX];
  assert_string_equal(rc_system_configuration_name(&sys, (size_t)standard, full, sizeof full),
                      "E1+E2/M1+M2");
  for (size_t size = 1; size < strlen("E1+E2/M1+M2"); size++) {
    char cut[16];
    memset(cut, 'x', sizeof cut);
    rc_system_configuration_name(&sys, (size_t)standard, cut, size);
    assert_int_equal(strlen(cut), size - 1);
    assert_memory_equal(cut, full, size - 1);
  }
  assert_string_equal(rc_system_configuration_name(&sys, sys.configurations, full, sizeof full),
                      "none");
}

/* Every malformed configuration text is refused with what is wrong. */
static void malformed_configuration_texts_say_what_is_wrong(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  const struct {
    const char *text, *needle;
  } bad[] = {
      {"", "expected a unit name"},
      {"E1/", "expected a unit name"},
      {"E1234567890123456789/M1", "expected a unit name"}, /* longer than a name */
      {"E3/M1", "unknown unit"},
      {"M1/E1", "group by group"},
      {"E1/M1/M2", "more groups than the system has"},
      {"E1/M1;", "expected '+', '/' or the end"},
      {"E1+E2", "every group needs at least one running unit"},
  };
  rc_configuration_t cfg;
  for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
    const char *why = NULL;
    assert_int_equal(rc_system_configuration_subsets(&sys, bad[b].text, &cfg, &why), RC_E_PARSE);
    if (why == NULL || strstr(why, bad[b].needle) == NULL) {
      fail_msg("'%s': '%s' does not say '%s'", bad[b].text, why ? why : "(none)",
               bad[b].needle);
    }
    assert_int_equal(rc_system_configuration_subsets(&sys, bad[b].text, &cfg, NULL),
                     RC_E_PARSE);
  }
  const char *why = NULL;
  assert_int_equal(rc_system_configuration_subsets(NULL, "E1/M1", &cfg, &why), RC_E_INVALID_ARG);
  assert_int_equal(rc_system_configuration_subsets(&sys, NULL, &cfg, &why), RC_E_INVALID_ARG);
  assert_int_equal(rc_system_configuration_subsets(&sys, "E1/M1", NULL, &why), RC_E_INVALID_ARG);
  assert_int_equal(rc_system_configuration_parse(&sys, "E1/M1", NULL), RC_E_INVALID_ARG);
  int c = -5;
  assert_int_equal(rc_system_configuration_parse(&sys, "E1/M1;", &c), RC_E_PARSE);
  /* blanks around the separators are allowed */
  assert_int_equal(rc_system_configuration_parse(&sys, " E1 + E2 /\tM2 ", &c), RC_OK);
  char name[RC_CONFIGURATION_NAME_MAX];
  assert_string_equal(rc_system_configuration_name(&sys, (size_t)c, name, sizeof name),
                      "E1+E2/M2");
}

/* Every state and parameter dimension has its unit and quantity; one past
 * the last has none. */
static void every_dimension_is_labelled_with_its_unit(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  char buf[64];
  static const char *const states[] = {"E1 leak_area_m2", "E2 leak_area_m2", "M1 eccentricity",
                                       "M2 eccentricity"};
  static const char *const params[] = {"E1 c_p", "E1 c_n", "E2 c_p", "E2 c_n", "M1 alpha",
                                       "M2 alpha"};
  assert_int_equal(sys.state_dim, 4);
  assert_int_equal(sys.param_dim, 6);
  for (size_t d = 0; d < sys.state_dim; d++) {
    assert_string_equal(rc_system_dim_label(&sys, 1, d, buf, sizeof buf), states[d]);
  }
  for (size_t d = 0; d < sys.param_dim; d++) {
    assert_string_equal(rc_system_dim_label(&sys, 0, d, buf, sizeof buf), params[d]);
  }
  assert_string_equal(rc_system_dim_label(&sys, 1, sys.state_dim, buf, sizeof buf), "?");
  assert_string_equal(rc_system_dim_label(&sys, 0, sys.param_dim, buf, sizeof buf), "?");
}

/* The fingerprint changes with each constraint, and not when none is set
 * (a system without constraints keeps the fingerprint it had before they
 * existed). */
static void the_fingerprint_covers_each_constraint(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  const uint64_t plain = rc_system_fingerprint(&sys);
  uint64_t seen[4] = {plain, 0, 0, 0};
  for (int k = 1; k < 4; k++) {
    rc_system_t c = sys;
    if (k == 1) c.max_switches = 3.0;
    if (k == 2) c.unit[2].min_on_steps = 2.0;
    if (k == 3) c.unit[0].min_off_steps = 2.0;
    seen[k] = rc_system_fingerprint(&c);
    for (int j = 0; j < k; j++) {
      assert_true(seen[k] != seen[j]);
    }
  }
  rc_system_t same = sys;
  same.unit[2].min_on_steps = 0.0;
  assert_true(rc_system_fingerprint(&same) == plain);
}

/* --- The chain --- */

static void stages_are_found_by_name_and_the_reference_chain_is_set_whole(void **state) {
  (void)state;
  rc_system_t sys;
  rc_system_reference(&sys);
  assert_int_equal(sys.stages, 2);
  assert_int_equal(rc_system_find_stage(&sys, "shaft"), 0);
  assert_int_equal(rc_system_find_stage(&sys, "electrical"), 1);
  assert_int_equal(rc_system_find_stage(&sys, "flow"), -1);
  assert_int_equal(rc_system_find_stage(&sys, "Shaft"), -1);
  assert_int_equal(rc_system_find_stage(&sys, ""), -1);
  assert_int_equal(rc_system_find_stage(NULL, "shaft"), -1);
  assert_int_equal(rc_system_find_stage(&sys, NULL), -1);
  /* a name past the chain's stages is not one of its stages */
  snprintf(sys.stage[2].name, RC_NAME_MAX, "fuel");
  assert_int_equal(rc_system_find_stage(&sys, "fuel"), -1);
  sys.stages = 3;
  assert_int_equal(rc_system_find_stage(&sys, "fuel"), 2);
  /* the reference chain replaces every stage, the third cleared */
  for (size_t k = 0; k < RC_MAX_STAGES; k++) {
    sys.stage[k] = (rc_stage_t){"x", "L/s", 0.5, 9.0};
  }
  sys.stages = RC_MAX_STAGES;
  rc_system_reference_chain(&sys);
  assert_int_equal(sys.stages, 2);
  assert_string_equal(sys.stage[0].name, "shaft");
  assert_string_equal(sys.stage[0].unit, "kW");
  assert_true(sys.stage[0].efficiency == 1.0 && sys.stage[0].load == 0.0);
  assert_string_equal(sys.stage[1].name, "electrical");
  assert_string_equal(sys.stage[1].unit, "kW");
  assert_true(sys.stage[1].efficiency == 0.85 && sys.stage[1].load == 6.0);
  rc_stage_t zero;
  memset(&zero, 0, sizeof zero);
  assert_memory_equal(&sys.stage[2], &zero, sizeof zero);
  assert_memory_equal(&sys.stage[3], &zero, sizeof zero);
  const char *why = "untouched";
  assert_int_equal(rc_system_layout(&sys, &why), RC_OK);
  /* the fingerprint covers every stage's name, unit, efficiency and load */
  const uint64_t h = rc_system_fingerprint(&sys);
  for (int change = 0; change < 5; change++) {
    rc_system_t other = sys;
    switch (change) {
    case 0: other.stage[1].name[0] = 'E'; break;
    case 1: snprintf(other.stage[0].unit, RC_STAGE_UNIT_MAX, "MW"); break;
    case 2: other.stage[1].efficiency = 0.86; break;
    case 3: other.stage[1].load = 6.5; break;
    default: other.stages = 1; break;
    }
    assert_true(rc_system_fingerprint(&other) != h);
  }
}

/* Each chain the layout cannot carry a mission on is refused with its
 * reason; so is a group that delivers a stage past the chain. */
static void chains_that_cannot_carry_a_mission_are_refused_with_the_reason(void **state) {
  (void)state;
  const char *chains = "1 to 4 stages", *named = "without a name or a unit",
             *eff = "efficiency must be in (0, 1]", *load = "load must be finite",
             *group = "without a kind or stage";
  const struct {
    int change;
    const char *needle;
  } bad[] = {
      {0, chains}, {1, chains}, {2, named}, {3, named}, {4, named}, {5, eff}, {6, eff},
      {7, eff},    {8, eff},    {9, eff},   {10, load}, {11, load}, {12, load}, {13, group},
      {14, group},
  };
  for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
    rc_system_t sys;
    rc_system_reference(&sys);
    switch (bad[b].change) {
    case 0: sys.stages = 0; break;
    case 1: sys.stages = RC_MAX_STAGES + 1; break;
    case 2: sys.stage[1].name[0] = '\0'; break;
    case 3: sys.stage[0].unit[0] = '\0'; break;
    case 4: sys.stages = 3; break; /* a third stage never described */
    case 5: sys.stage[1].efficiency = 0.0; break;
    case 6: sys.stage[1].efficiency = 1.0 + 1e-12; break;
    case 7: sys.stage[1].efficiency = NAN; break;
    case 8: sys.stage[0].efficiency = 0.9; break; /* nothing converts into the mission's */
    case 9: sys.stage[1].efficiency = -0.5; break;
    case 10: sys.stage[1].load = -1e-9; break;
    case 11: sys.stage[0].load = NAN; break;
    case 12: sys.stage[1].load = INFINITY; break;
    case 13: sys.group[0].stage = 2; break; /* the engines deliver past the two stages */
    default: sys.stages = 1; break;         /* the engines' electrical stage taken away */
    }
    const char *why = NULL;
    assert_int_equal(rc_system_layout(&sys, &why), RC_E_INVALID_ARG);
    if (why == NULL || strstr(why, bad[b].needle) == NULL) {
      fail_msg("case %zu: '%s' does not say '%s'", b, why ? why : "(none)", bad[b].needle);
    }
    assert_int_equal(rc_system_layout(&sys, NULL), RC_E_INVALID_ARG);
  }
  /* The edges are chains: efficiency 1 on every stage, a load of 1e12, four
   * stages, one stage with every group on it. */
  rc_system_t sys;
  rc_system_reference(&sys);
  sys.stage[1].efficiency = 1.0;
  sys.stage[1].load = 1e12;
  sys.stage[0].load = 0.5;
  assert_int_equal(rc_system_layout(&sys, NULL), RC_OK);
  sys.stages = RC_MAX_STAGES;
  sys.stage[2] = (rc_stage_t){"fuel", "kg/h", 0.3, 0.0};
  sys.stage[3] = (rc_stage_t){"tank", "kg/h", 1e-9, 2.0};
  sys.group[0].stage = 3;
  assert_int_equal(rc_system_layout(&sys, NULL), RC_OK);
  sys.stages = 1;
  sys.group[0].stage = 0;
  assert_int_equal(rc_system_layout(&sys, NULL), RC_OK);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_reference_is_built_from_the_kinds_defaults),
      cmocka_unit_test(layouts_that_cannot_be_numbered_are_refused_with_the_reason),
      cmocka_unit_test(restricting_keeps_the_chosen_in_order_and_never_none),
      cmocka_unit_test(lookups_of_nothing_find_nothing),
      cmocka_unit_test(configuration_names_are_cut_to_the_room_given),
      cmocka_unit_test(malformed_configuration_texts_say_what_is_wrong),
      cmocka_unit_test(every_dimension_is_labelled_with_its_unit),
      cmocka_unit_test(the_fingerprint_covers_each_constraint),
      cmocka_unit_test(stages_are_found_by_name_and_the_reference_chain_is_set_whole),
      cmocka_unit_test(chains_that_cannot_carry_a_mission_are_refused_with_the_reason),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
