/* Shared by the cmocka unit tests (tests/test_<module>.c): the includes
 * cmocka needs, and a tolerance check that reports both numbers. */
#ifndef RECONF_TESTS_UNIT_H
#define RECONF_TESTS_UNIT_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>

/* Wall-clock allowances of the deadline and cancellation tests are multiplied
 * by this: 1 natively; tests/CMakeLists.txt sets it for builds whose tests run
 * under an emulator (tools/cross: qemu-aarch64 runs the planner about 10 to 20
 * times slower than the host does). */
#ifndef UNIT_TIME_SCALE
#define UNIT_TIME_SCALE 1
#endif

/* M_PI is POSIX, not C11. */
#define UNIT_PI 3.14159265358979323846

/* Fails unless |actual - expected| <= abs_tol + rel_tol * |expected|. */
#define assert_close(actual, expected, rel_tol, abs_tol)                                       \
  unit_assert_close((actual), (expected), (rel_tol), (abs_tol), #actual, __FILE__, __LINE__)

static inline void unit_assert_close(double actual, double expected, double rel_tol,
                                     double abs_tol, const char *what, const char *file,
                                     int line) {
  const double err = fabs(actual - expected);
  if (!(err <= abs_tol + rel_tol * fabs(expected))) {
    print_error("%s = %.17g, expected %.17g (error %.3g, allowed %.3g + %.3g relative)\n", what,
                actual, expected, err, abs_tol, rel_tol);
    _fail(file, line);
  }
}

/* The whole file at `path` into buf (size bytes, NUL-terminated); returns
 * its length. Fails when the file cannot be opened or does not fit, so a
 * long file is never read in part. */
static inline size_t unit_read_text(const char *path, char *buf, size_t size) {
  FILE *f = fopen(path, "rb");
  if (f == NULL) {
    fail_msg("cannot open %s", path);
  }
  const size_t n = fread(buf, 1, size, f);
  fclose(f);
  if (n >= size) {
    fail_msg("%s does not fit in %zu bytes", path, size - 1);
  }
  buf[n] = '\0';
  return n;
}

#endif
