/* Seconds on the monotonic clock, for deadlines and timings inside the
 * library (the planner, its local search and first plan, the root-parallel
 * planner). The including file defines _POSIX_C_SOURCE (clock_gettime).
 * Private to the library. */
#ifndef RECONF_MONOTONIC_H
#define RECONF_MONOTONIC_H

#include <time.h>

static inline double rc_monotonic_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
