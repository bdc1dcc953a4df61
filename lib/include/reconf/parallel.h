/* Root-parallel MCTSUP: `threads` independent searches of the same root, each
 * with its own share of the arena, its own model instances (made by the
 * caller's factory, model.h) and its own
 * random stream, run on worker threads started once at create, and merged by
 * keeping the best plan. Planning allocates nothing and starts no thread. The
 * answer depends only on the inputs, the caller's generator and the thread
 * count; with one thread it is exactly rc_planner_plan's. See
 * docs/planner.md ("Root-parallel search"). */
#ifndef RECONF_PARALLEL_H
#define RECONF_PARALLEL_H

#include "reconf/model.h"
#include "reconf/planner.h"
#include "reconf/powerchain.h"

#define RC_MAX_THREADS 16

typedef struct rc_parallel rc_parallel_t;

/* Create the searches for `cfg` on `threads` threads (1..RC_MAX_THREADS):
 * each thread gets mem_size / threads bytes of `mem` (caller-owned, not freed
 * here) for its planner and cfg->iterations / threads of the iteration
 * budget (the first ones one more for the remainder); the deadline applies
 * to each. Each thread's model instances come from `factory` (copied; its
 * context must outlive the planner, which calls its release, if any, in
 * rc_parallel_destroy; on failure it is not released). On failure
 * returns NULL and sets *status (if not NULL): RC_E_INVALID_ARG for a bad
 * config or thread count, RC_E_NO_MEMORY when a thread's share is below
 * rc_planner_min_bytes or memory or a thread cannot be had. */
rc_parallel_t *rc_parallel_create_with(const rc_planner_config_t *cfg, unsigned threads,
                                       const rc_model_factory_t *factory, void *mem,
                                       size_t mem_size, rc_status_t *status);

/* rc_parallel_create_with for a system's power chain (powerchain.h): every
 * thread's workspaces are created from `sys` (copied), the rollouts' with
 * `rollout_integrator` (RK4 with `rk4_substeps`). */
rc_parallel_t *rc_parallel_create(const rc_planner_config_t *cfg, unsigned threads,
                                  const rc_system_t *sys,
                                  rc_integrator_kind_t rollout_integrator, unsigned rk4_substeps,
                                  void *mem, size_t mem_size, rc_status_t *status);

/* Stop the workers and free what create allocated; NULL is accepted. */
void rc_parallel_destroy(rc_parallel_t *par);

unsigned rc_parallel_threads(const rc_parallel_t *par);

/* Plan as rc_planner_plan does. With more than one thread, the searches'
 * generators are seeded from draws of `rng`; the answer is the searched plan
 * with the least loss (the objective's loss of its CVODE replay on the full
 * set plus its change penalties; ties to the lowest thread), and the
 * statistics add up over the threads (seconds is the wall-clock time). Fails
 * only if every thread failed, with the first thread's error. */
rc_status_t rc_parallel_plan(rc_parallel_t *par, const rc_particles_t *root,
                             const rc_mission_t *mission, size_t step, int previous,
                             rc_rng_t *rng, rc_plan_t *out);

/* rc_planner_set_history on every thread's planner, for the next
 * rc_parallel_plan. */
rc_status_t rc_parallel_set_history(rc_parallel_t *par, const rc_history_t *history);

/* rc_planner_root_alternatives of the search whose plan the last
 * successful rc_parallel_plan returned (with one thread, the planner's):
 * its visits sum to that search's iterations, not to the total. 0 when
 * cfg.explain is off or the last plan failed. */
size_t rc_parallel_root_alternatives(const rc_parallel_t *par, rc_alternative_t *out, size_t cap);

#endif
