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
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
