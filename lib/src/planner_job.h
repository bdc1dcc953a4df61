/* The planner's entry for the root-parallel planner (parallel.c): a plan
 * whose deadline and time count from a start the caller read, so that a
 * search thread that starts late still ends at the decision's deadline, not
 * at its own start plus the deadline. Private to the library. */
#ifndef RECONF_PLANNER_JOB_H
#define RECONF_PLANNER_JOB_H

#include "reconf/planner.h"

/* rc_planner_plan, with start_s (on the planner's clock, cfg.clock) as
 * the moment its deadline and stats.seconds count from. */
rc_status_t rc_planner_plan_from(rc_planner_t *planner, const rc_particles_t *root,
                                 const rc_mission_t *mission, size_t step, int previous,
                                 rc_rng_t *rng, double start_s, rc_plan_t *out);

#endif
