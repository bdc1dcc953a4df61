/* The clock the planner reads for its deadline and its timings. By default
 * it is CLOCK_MONOTONIC; a caller may pass its own, which is how the tests
 * check the deadline's exact path without depending on how fast the machine
 * is (docs/testing.md, "Time in tests"). */
#ifndef RECONF_CLOCK_H
#define RECONF_CLOCK_H

typedef struct {
  /* Seconds on a clock that never goes back. With the root-parallel planner
   * it is called from every search thread at once, so it must be safe to
   * call concurrently. */
  double (*now_s)(void *ctx);
  void *ctx; /* passed to now_s; owned by the caller */
} rc_clock_t;

/* The time on `clock`, or on CLOCK_MONOTONIC when clock is NULL. */
double rc_clock_now_s(const rc_clock_t *clock);

#endif
