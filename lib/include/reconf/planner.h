/* MCTSUP planner (paper section 2.1): Monte Carlo tree search over the 9
 * configurations in which every node stands for a whole particle set. The
 * planner lives in one caller-supplied arena and never allocates while
 * planning. See docs/planner.md for the design and the defaults. */
#ifndef RECONF_PLANNER_H
#define RECONF_PLANNER_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/mission.h"
#include "reconf/particles.h"
#include "reconf/propulsion.h"
#include "reconf/rng.h"
#include "reconf/status.h"

/* Default rollout subsample: rollout returns only guide the search (the
 * answer is judged on all particles, see exact_margin), and their noise
 * depends on this count, not on the root's. docs/planner.md has the
 * measurements behind it. */
#define RC_DEFAULT_ROLLOUT_PARTICLES 20

/* How a rollout chooses configurations after the tree. */
typedef enum {
  RC_ROLLOUT_UNIFORM,  /* uniform over the 9 */
  RC_ROLLOUT_FEASIBLE, /* uniform over those that meet the step for the mean state */
  RC_ROLLOUT_STANDARD, /* (E12, M12) */
  RC_ROLLOUT_BALANCED, /* both engines; the feasible motor set that keeps the worse
                          motor's mean eccentricity lowest after the step */
  RC_ROLLOUT_POLICIES  /* count, not a policy */
} rc_rollout_policy_t;

/* How the answer is read off the search. */
typedef enum {
  RC_ANSWER_BEST_SEQUENCE, /* the best whole sequence (tree path + rollout) evaluated */
  RC_ANSWER_MOST_VISITED,  /* the classic MCTS answer: the most visited path */
} rc_answer_t;

/* What the search maximises. */
typedef enum {
  RC_OBJECTIVE_SUMMED_RISK,     /* the paper: reward -risk_t, summed */
  RC_OBJECTIVE_MISSION_SUCCESS, /* probability of no shortfall on any remaining step */
} rc_objective_t;

typedef struct {
  size_t particles;         /* particles in the root set (n) */
  size_t rollout_particles; /* particles propagated in rollouts, 1..n; default
                               RC_DEFAULT_ROLLOUT_PARTICLES (or n if fewer) */
  uint64_t iterations;      /* iteration budget; 0 = none (then a deadline is needed) */
  double deadline_ms;       /* wall-clock budget; 0 = none */
  double exploration;       /* UCT constant, relative to the observed return range */
  rc_rollout_policy_t rollout;
  rc_objective_t objective;
  double change_penalty;    /* subtracted from the reward per configuration change; 0 = off */
  size_t max_stored_sets;   /* nodes that may keep their particle states; the others
                               recompute them from an ancestor. SIZE_MAX = as many as fit */
  rc_answer_t answer;
  double exact_margin;      /* with rollouts on a subsample (rollout_particles < particles)
                               and the best-sequence answer: a sequence whose estimated
                               return is within this of the best exact one is replayed on
                               all particles, and only exact returns choose the answer */
  /* Exact shortcuts (docs/planner.md), on by default; off only to measure them. */
  int share_leak_areas;        /* nodes with the same engine history share leak areas */
  int skip_irrelevant_engines; /* skip leak work that cannot matter: the leak ODE in rollouts,
                                  P_max in steps whose engines meet D_t at A_L,max */
} rc_planner_config_t;

/* The defaults of docs/planner.md for a root set of `particles`. */
void rc_planner_config_default(rc_planner_config_t *cfg, size_t particles);

/* Check a configuration; on error *why (if not NULL) names the problem. */
rc_status_t rc_planner_config_check(const rc_planner_config_t *cfg, const char **why);

/* Parse a rollout policy name ("uniform", "feasible", "standard", "balanced"). */
rc_status_t rc_rollout_policy_parse(const char *name, rc_rollout_policy_t *out);
const char *rc_rollout_policy_name(rc_rollout_policy_t policy);

/* Smallest arena that holds the fixed workspace of `cfg` plus the root and
 * its 9 children. */
size_t rc_planner_min_bytes(const rc_planner_config_t *cfg);

typedef struct rc_planner rc_planner_t;

/* Lay a planner out in `mem` (mem_size bytes, caller-owned, not freed by the
 * planner). `tree` propagates sets of cfg->particles particles and `rollout`
 * sets of cfg->rollout_particles (the same workspace when the counts agree);
 * both stay owned by the caller and must outlive the planner. On failure
 * returns NULL and sets *status (if not NULL): RC_E_INVALID_ARG for a bad
 * config, RC_E_SIZE_MISMATCH for workspaces of the wrong count,
 * RC_E_NO_MEMORY when mem_size < rc_planner_min_bytes(cfg). */
rc_planner_t *rc_planner_create(const rc_planner_config_t *cfg, rc_propulsion_t *tree,
                                rc_propulsion_t *rollout, void *mem, size_t mem_size,
                                rc_status_t *status);

typedef struct {
  uint64_t iterations;   /* iterations run */
  size_t nodes;          /* tree nodes created, root included */
  size_t node_capacity;  /* nodes the arena holds */
  size_t stored_sets;    /* nodes that keep their own motor states */
  size_t set_capacity;   /* motor-state slots the arena holds */
  size_t leak_sets;      /* leak-pool entries in use (one per engine history kept) */
  size_t leak_capacity;  /* leak-pool entries the arena holds */
  size_t arena_bytes;    /* bytes of the arena in use (fixed at create) */
  size_t arena_size;     /* bytes given */
  uint64_t transitions;  /* particle-set transitions with the leak ODE (tree + rollout) */
  uint64_t reused_engine_steps; /* tree steps that reused the leak areas of a node with the
                                   same engine history instead of integrating */
  int rollouts_skipped_engines; /* rollouts stepped only the motors (docs/planner.md) */
  uint64_t particle_steps; /* particles times steps propagated */
  uint64_t exact_replays; /* subsampled rollouts replayed on all particles (exact_margin) */
  double seconds;        /* wall-clock planning time */
  int arena_full;        /* the search stopped expanding for lack of nodes */
  int deadline_hit;      /* the deadline ended the search */
} rc_planner_stats_t;

typedef struct {
  rc_configuration_t chosen;            /* configuration to apply now */
  size_t steps;                         /* remaining steps, the current one included */
  rc_configuration_t plan[RC_MAX_STEPS]; /* see rc_answer_t; with MOST_VISITED the
                                           path is continued by the greedy policy */
  double predicted_risk[RC_MAX_STEPS];  /* step risk along the plan, full particle set */
  double predicted_summed_risk;
  double predicted_success;             /* fraction of particles never short on the plan */
  size_t tree_depth;                    /* plan steps taken from tree nodes */
  double search_return;                 /* the search's return for the answer's sequence
                                           (rollout particles and integrator) */
  rc_planner_stats_t stats;
} rc_plan_t;

/* Plan from `root` (cfg->particles particles, the estimate at the start of
 * step `step` of `mission`), `previous` being the configuration applied in
 * the step before (for the change penalty). Uses `rng` for every random
 * draw. RC_E_DEADLINE if the deadline passed before the root's 9 children
 * existed; RC_E_SOLVER if a transition failed; RC_E_INVALID_ARG for a step
 * outside the mission or a set of the wrong size. */
rc_status_t rc_planner_plan(rc_planner_t *planner, const rc_particles_t *root,
                            const rc_mission_t *mission, size_t step,
                            rc_configuration_t previous, rc_rng_t *rng, rc_plan_t *out);

#endif
