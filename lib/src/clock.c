/* The planner's clock: CLOCK_MONOTONIC, or one the caller injects. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include "reconf/clock.h"

#include <time.h>

double rc_clock_now_s(const rc_clock_t *clock) {
  if (clock != NULL) {
    return clock->now_s(clock->ctx);
  }
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
