/* apps/app_common: the INI wrapper that refuses duplicate keys (for
 * reconfd's --config), empty list entries and non-regular files. */
#define _POSIX_C_SOURCE 200809L /* mkfifo, mkdtemp */

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "app_common.h"

typedef struct {
  int entries;
} count_t;

static int count_entry(void *user, const char *section, const char *name, const char *value) {
  (void)section, (void)name, (void)value;
  ((count_t *)user)->entries++;
  return 1;
}

static void duplicate_keys_are_refused_with_their_line(void **state) {
  (void)state;
  count_t c = {0};
  int reported = -1;
  assert_int_equal(app_ini_parse_unique("t", "a.ini", "[r]\na = 1\nb = 2\n", count_entry, &c,
                                        &reported),
                   0);
  assert_int_equal(reported, 0);
  assert_int_equal(c.entries, 2);
  c.entries = 0;
  assert_int_equal(app_ini_parse_unique("t", "a.ini", "[r]\na = 1\nb = 2\n\na = 3\n",
                                        count_entry, &c, &reported),
                   5);
  assert_int_equal(reported, 1);
  assert_int_equal(c.entries, 2); /* the duplicate never reached the handler */
  /* also when the section is given twice */
  c.entries = 0;
  assert_int_equal(app_ini_parse_unique("t", "a.ini", "[r]\na = 1\n[s]\na = 1\n[r]\na = 2\n",
                                        count_entry, &c, &reported),
                   6);
  assert_int_equal(reported, 1);
  /* a syntax error is left to the caller */
  assert_int_equal(app_ini_parse_unique("t", "a.ini", "[r]\nno equals sign\n", count_entry, &c,
                                        &reported),
                   2);
  assert_int_equal(reported, 0);
}

static void empty_list_entries_are_found(void **state) {
  (void)state;
  assert_false(app_list_has_empty_entry("1"));
  assert_false(app_list_has_empty_entry("1,2,3"));
  assert_true(app_list_has_empty_entry(""));
  assert_true(app_list_has_empty_entry("1,,2"));
  assert_true(app_list_has_empty_entry("1,"));
  assert_true(app_list_has_empty_entry(",1"));
}

static void only_regular_files_are_read(void **state) {
  (void)state;
  char dir[] = "/tmp/test_app_common.XXXXXX";
  assert_non_null(mkdtemp(dir));
  char fifo[64], file[64];
  snprintf(fifo, sizeof fifo, "%s/fifo", dir);
  snprintf(file, sizeof file, "%s/file", dir);
  assert_int_equal(mkfifo(fifo, 0600), 0);
  const char *why = NULL;
  assert_null(app_read_file(fifo, 1024, &why)); /* at once: no writer needed */
  assert_non_null(strstr(why, "not a regular file"));
  assert_null(app_read_file(dir, 1024, &why));
  assert_null(app_read_file("/dev/null", 1024, &why));
  FILE *f = fopen(file, "w");
  assert_non_null(f);
  fputs("[r]\na = 1\n", f);
  fclose(f);
  char *text = app_read_file(file, 1024, &why);
  assert_non_null(text);
  assert_string_equal(text, "[r]\na = 1\n");
  free(text);
  assert_null(app_read_file(file, 4, &why));
  assert_string_equal(why, "file too large");
  unlink(fifo);
  unlink(file);
  rmdir(dir);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(duplicate_keys_are_refused_with_their_line),
      cmocka_unit_test(empty_list_entries_are_found),
      cmocka_unit_test(only_regular_files_are_read),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
