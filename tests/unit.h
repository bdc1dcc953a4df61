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
#include <stdatomic.h>
#include <stdio.h>

#include "reconf/clock.h"

/* A clock to inject into the planner (reconf/clock.h) in the deadline and
 * cancellation tests: every read advances it by tick_s, so a deadline
 * passes after a fixed number of reads, the same on every machine however
 * fast or loaded (docs/testing.md, "Time in tests"). With `cancel` set, the
 * read numbered cancel_at (from 1) also sets *cancel: a stop request at a
 * point of the search fixed by its work, not by a sleeping thread. Safe to
 * read from several threads at once. */
typedef struct {
  atomic_uint_fast64_t reads;
  double tick_s;
  atomic_int *cancel;
  uint64_t cancel_at;
} unit_tick_clock_t;

static inline double unit_tick_now_s(void *ctx) {
  unit_tick_clock_t *c = ctx;
  const uint64_t read = (uint64_t)atomic_fetch_add(&c->reads, 1) + 1;
  if (c->cancel != NULL && read == c->cancel_at) {
    atomic_store(c->cancel, 1);
  }
  return c->tick_s * (double)read;
}

/* A tick clock of tick_s seconds a read, and the rc_clock_t that reads it. */
static inline rc_clock_t unit_tick_clock(unit_tick_clock_t *c, double tick_s) {
  atomic_init(&c->reads, 0);
  c->tick_s = tick_s;
  c->cancel = NULL;
  c->cancel_at = 0;
  return (rc_clock_t){.now_s = unit_tick_now_s, .ctx = c};
}

/* Clock reads so far. */
static inline uint64_t unit_tick_reads(unit_tick_clock_t *c) {
  return (uint64_t)atomic_load(&c->reads);
}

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
