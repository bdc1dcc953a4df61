/* The version (reconf/version.h, generated from project(VERSION)). */
#include "unit.h"

#include <stdio.h>
#include <string.h>

#include "reconf/version.h"

static void the_library_reports_the_version_of_its_header(void **state) {
  (void)state;
  assert_non_null(rc_version_string());
  assert_string_equal(rc_version_string(), RC_VERSION_STRING);
}

static void the_string_is_major_dot_minor_dot_patch(void **state) {
  (void)state;
  char text[64];
  snprintf(text, sizeof text, "%d.%d.%d", RC_VERSION_MAJOR, RC_VERSION_MINOR, RC_VERSION_PATCH);
  assert_string_equal(text, RC_VERSION_STRING);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_library_reports_the_version_of_its_header),
      cmocka_unit_test(the_string_is_major_dot_minor_dot_patch),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
