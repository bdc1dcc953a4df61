/* Status codes and their messages (reconf/status.h). */
#include "unit.h"

#include <string.h>

#include "reconf/status.h"

static const rc_status_t all_codes[] = {
    RC_OK,       RC_E_INVALID_ARG, RC_E_NO_MEMORY,   RC_E_CAPACITY,  RC_E_SIZE_MISMATCH,
    RC_E_SOLVER, RC_E_PARSE,       RC_E_UNKNOWN_KEY, RC_E_NOT_FOUND, RC_E_STATE,
    RC_E_DEADLINE,
};
#define CODE_COUNT (sizeof all_codes / sizeof all_codes[0])

static void every_code_has_a_non_empty_message(void **state) {
  (void)state;
  for (size_t i = 0; i < CODE_COUNT; i++) {
    const char *msg = rc_strerror(all_codes[i]);
    assert_non_null(msg);
    assert_true(strlen(msg) > 0);
  }
}

static void every_code_has_a_distinct_message(void **state) {
  (void)state;
  for (size_t i = 0; i < CODE_COUNT; i++) {
    for (size_t j = i + 1; j < CODE_COUNT; j++) {
      assert_string_not_equal(rc_strerror(all_codes[i]), rc_strerror(all_codes[j]));
    }
  }
}

static void codes_are_distinct_and_only_ok_is_zero(void **state) {
  (void)state;
  assert_int_equal(RC_OK, 0);
  /* The list above is complete: the codes are 0 .. CODE_COUNT - 1. */
  for (size_t i = 0; i < CODE_COUNT; i++) {
    assert_int_equal(all_codes[i], (int)i);
  }
  for (size_t i = 0; i < CODE_COUNT; i++) {
    for (size_t j = i + 1; j < CODE_COUNT; j++) {
      assert_int_not_equal(all_codes[i], all_codes[j]);
    }
    if (i > 0) {
      assert_int_not_equal(all_codes[i], 0);
    }
  }
}

static void unknown_code_gives_a_non_null_message_that_is_not_success(void **state) {
  (void)state;
  const rc_status_t unknown[] = {(rc_status_t)(RC_E_DEADLINE + 1), (rc_status_t)1000};
  for (size_t i = 0; i < sizeof unknown / sizeof unknown[0]; i++) {
    const char *msg = rc_strerror(unknown[i]);
    assert_non_null(msg);
    assert_true(strlen(msg) > 0);
    assert_string_not_equal(msg, rc_strerror(RC_OK));
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(every_code_has_a_non_empty_message),
      cmocka_unit_test(every_code_has_a_distinct_message),
      cmocka_unit_test(codes_are_distinct_and_only_ok_is_zero),
      cmocka_unit_test(unknown_code_gives_a_non_null_message_that_is_not_success),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
