/* MCTSUP planner (paper section 2.1): Monte Carlo tree search over a
 * system's configurations in which every node stands for a whole particle
 * set. It sees the system only through the model interface (model.h). The
 * planner lives in one caller-supplied arena and never allocates while
 * planning. See docs/planner.md for the design and the defaults. */
#ifndef RECONF_PLANNER_H
#define RECONF_PLANNER_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "reconf/clock.h"
#include "reconf/constraints.h"
#include "reconf/mission.h"
#include "reconf/model.h"
#include "reconf/particles.h"
#include "reconf/rng.h"
#include "reconf/rollout.h"
#include "reconf/status.h"

/* Default rollout subsample: rollout returns only guide the search (the
 * answer is judged on all particles, see exact_margin), and their noise
 * depends on this count, not on the root's. docs/planner.md has the
 * measurements behind it. */
#define RC_DEFAULT_ROLLOUT_PARTICLES 20

/* How the answer is read off the search. */
typedef enum {
  RC_ANSWER_BEST_SEQUENCE, /* the best whole sequence (tree path + rollout) evaluated */
  RC_ANSWER_MOST_VISITED,  /* the classic MCTS answer: the most visited path */
} rc_answer_t;

/* What the planner does with its best sequence once the tree search ends
 * (docs/planner.md, "Improving the best sequence"). */
typedef enum {
  RC_IMPROVE_NONE,  /* answer with the search's best sequence as it is */
  RC_IMPROVE_LOCAL, /* local search on it with exact replays on all particles */
} rc_improve_t;

/* Most restarts of the local search a configuration may ask for. */
#define RC_MAX_IMPROVE_KICKS 100000u
/* Largest work share of the restarts (improve_kick_share). */
#define RC_MAX_IMPROVE_KICK_SHARE 1000.0
/* The default: restarts while their work stays within a quarter of the work
 * before them (docs/planner.md, "Restarts bounded by work"); their count is
 * then RC_MAX_IMPROVE_KICKS, so a share of 0 with the default count asks for
 * that many restarts. */
#define RC_DEFAULT_IMPROVE_KICK_SHARE 0.25
/* The default: the first 8 restarts may spend up to the work before them,
 * whatever the share; the share bounds the ones after them (docs/planner.md,
 * "A floor of restarts"). */
#define RC_DEFAULT_IMPROVE_MIN_KICKS 8u

/* The default bound of the exact solution (exact_sequences): a remaining
 * problem of at most this many configuration sequences is solved by
 * enumerating them (docs/planner.md, "Small problems solved exactly"). */
#define RC_DEFAULT_EXACT_SEQUENCES 4096u
/* Largest bound a configuration may ask for. */
#define RC_MAX_EXACT_SEQUENCES 1000000u
/* The default: the tree search ends after 500 iterations in a row without
 * a better sequence (docs/planner.md, "When the tree stops finding"). */
#define RC_DEFAULT_STALL_ITERATIONS 500u
/* The apps' default deadline per decision (reconfd, reconf-sim's in-process
 * planners, the Python package's plan and simulate), not the library's:
 * rc_planner_config_default keeps none, for a library caller to choose. A
 * bound, not a budget: the examples' decisions take up to about 1.8 s on the
 * project's machines, and a deadline that binds there cuts their search
 * short (1000 ms was measured to: docs/deployment.md, "Memory and time"),
 * while a mission step lasts minutes to hours, so 5 s old is still fresh. */
#define RC_DEFAULT_DEADLINE_MS 5000.0

/* What the search maximises. */
typedef enum {
  RC_OBJECTIVE_SUMMED_RISK,     /* the paper: reward -risk_t, summed */
  RC_OBJECTIVE_MISSION_SUCCESS, /* probability of no shortfall on any remaining step */
  RC_OBJECTIVE_TIME_TO_SHORTFALL, /* expected steps met before the first shortfall */
  RC_OBJECTIVE_SUCCESS_THEN_TIME, /* lexicographic: mission success, then time to the
                                     first shortfall (docs/planner.md, "Objectives") */
  RC_OBJECTIVE_SUCCESS_THEN_STEPS, /* mission success, then the steps kept after the
                                      first shortfall too: time to it and steps met,
                                      equally (docs/planner.md, "Objectives") */
} rc_objective_t;
#define RC_OBJECTIVES 5

/* The objective of that name ("summed-risk", "mission-success",
 * "time-to-shortfall", "success-then-time", in the enum's order);
 * RC_E_NOT_FOUND for another name, RC_E_INVALID_ARG for NULL. */
rc_status_t rc_objective_parse(const char *name, rc_objective_t *out);

/* Its name, or NULL for a value outside the enum. */
const char *rc_objective_name(rc_objective_t objective);

typedef struct {
  size_t particles;         /* particles in the root set (n) */
  size_t rollout_particles; /* particles propagated in rollouts, 1..n; default
                               RC_DEFAULT_ROLLOUT_PARTICLES (or n if fewer) */
  uint64_t iterations;      /* iteration budget; 0 = none (then a deadline is needed) */
  double deadline_ms;       /* wall-clock budget; 0 = none */
  const rc_clock_t *clock;  /* NULL (the default): CLOCK_MONOTONIC; else the clock read for
                               the deadline and stats.seconds (the caller's, outliving the
                               planner; tests inject one, docs/testing.md) */
  const atomic_int *cancel; /* NULL, or a flag another thread (or a signal handler) sets:
                               the search stops within one iteration of seeing it non-zero
                               and answers with the best plan so far */
  double exploration;       /* UCT constant, relative to the observed return range */
  rc_rollout_policy_t rollout;
  rc_objective_t objective;
  double change_penalty;    /* subtracted from the reward per configuration change; 0 = off */
  size_t max_stored_sets;   /* nodes that may keep their particle states; the others
                               recompute them from an ancestor. SIZE_MAX = as many as fit */
  rc_answer_t answer;
  rc_improve_t improve;     /* with the best-sequence answer */
  int greedy_seed;          /* with the best-sequence answer: start from the greedy sequence
                               (each step the least loss), replayed on all particles */
  unsigned improve_kicks;   /* with improve: restarts of the local search from the best
                               sequence with a random window changed (iterated local
                               search); the better result is kept */
  double improve_kick_share; /* with improve_kicks: the restarts stop once their work (particle
                                group steps, counted, not timed) would pass this many times
                                the work before them (tree search, rollouts, first plan and
                                first descent); 0 = no such bound, at most
                                RC_MAX_IMPROVE_KICK_SHARE. Applies with an iteration
                                budget: with a deadline alone (iterations 0) the restarts
                                run until the deadline */
  unsigned improve_min_kicks; /* with improve_kicks and improve_kick_share: the first this
                                 many restarts (at most improve_kicks) stop only once their
                                 work would pass the work before them (or the share's bound,
                                 if larger); the share bounds those after them; a deadline
                                 still stops them. At most RC_MAX_IMPROVE_KICKS */
  double search_share;      /* with improve and a deadline: the share of the deadline the
                               tree search gets, (0, 1]; the local search has the rest */
  double exact_margin;      /* with rollouts on a subsample (rollout_particles < particles)
                               and the best-sequence answer: a sequence whose estimated
                               return is within this of the best exact one is replayed on
                               all particles, and only exact returns choose the answer */
  /* Exact shortcuts (docs/planner.md), on by default; off only to measure them. */
  int share_group_states; /* nodes with the same history of a group share its states */
  int skip_safe_groups;   /* skip the states of groups that cannot fall short: their
                             shortfall checks, and their steps in rollouts that need
                             them nowhere */
  uint64_t stall_iterations; /* the tree search also ends once this many iterations in a row
                               have not improved the best sequence (exact returns); 0 =
                               never (the iteration budget or deadline alone) */
  uint64_t exact_sequences; /* with the best-sequence answer: when the remaining steps allow
                               at most this many configuration sequences (and, with an
                               iteration budget, their whole tree has at most `iterations`
                               nodes), every sequence is evaluated on all particles with
                               branch and bound and the best is the answer, without the
                               tree search or the local search; 0 = never; at most
                               RC_MAX_EXACT_SEQUENCES */
  int explain;            /* keep, for each configuration the first step allows, the best
                             sequence starting with it and replay it on every particle
                             after the search, for rc_planner_root_alternatives; 0 = off
                             (the default: it costs one exact replay per alternative) */
} rc_planner_config_t;

/* The defaults of docs/planner.md for a root set of `particles`. */
void rc_planner_config_default(rc_planner_config_t *cfg, size_t particles);

/* Check a configuration; on error *why (if not NULL) names the problem. */
rc_status_t rc_planner_config_check(const rc_planner_config_t *cfg, const char **why);

/* Smallest arena that holds the fixed workspace of `cfg` for `model` (the
 * tree's model) plus the root and one child per configuration. */
size_t rc_planner_min_bytes(const rc_planner_config_t *cfg, const rc_model_t *model);

typedef struct rc_planner rc_planner_t;

/* Lay a planner out in `mem` (mem_size bytes, caller-owned, not freed by the
 * planner). `tree` propagates sets of cfg->particles particles and `rollout`
 * sets of cfg->rollout_particles (two instances of one model, or the same
 * one when the counts agree); the models' workspaces stay owned by the
 * caller and must outlive the planner (the rc_model_t values are copied).
 * On failure returns NULL and sets *status (if not NULL):
 * RC_E_INVALID_ARG for a bad config, RC_E_SIZE_MISMATCH for models of the
 * wrong count, RC_E_NO_MEMORY when mem_size < rc_planner_min_bytes. */
rc_planner_t *rc_planner_create(const rc_planner_config_t *cfg, const rc_model_t *tree,
                                const rc_model_t *rollout, void *mem, size_t mem_size,
                                rc_status_t *status);

typedef struct {
  uint64_t iterations;   /* iterations run */
  size_t nodes;          /* tree nodes created, root included */
  size_t node_capacity;  /* nodes the arena holds */
  size_t stored_sets;    /* nodes that keep their own shortfall flags */
  size_t set_capacity;   /* flag slots the arena holds */
  size_t group_sets;     /* group-state pool entries in use (one per group history kept) */
  size_t group_capacity; /* group-state pool entries the arena holds, over all groups */
  size_t arena_bytes;    /* bytes of the arena in use (fixed at create) */
  size_t arena_size;     /* bytes given */
  uint64_t group_steps;  /* group-state steps computed, over the tree and rollouts */
  uint64_t steps_of_group[RC_MAX_GROUPS]; /* the same per group (on the reference, group 0's
                                             are the leak-ODE integrations) */
  uint64_t reused_group_steps; /* tree steps of a group that reused the states of a node
                                  with the same group history instead of computing them */
  unsigned rollout_skipped_groups; /* bit g: rollouts never step group g (docs/planner.md;
                                      with constraints, unless a rollout must leave it
                                      partly off, docs/constraints.md) */
  uint64_t particle_steps; /* particles times steps propagated */
  uint64_t exact_replays; /* subsampled rollouts replayed on all particles (exact_margin) */
  uint64_t improve_trials; /* sequences the local search tried (cfg.improve) */
  uint64_t improvements;   /* of them, those that improved the best sequence */
  uint64_t improve_skipped; /* moves not tried: they change only groups never short */
  uint64_t improve_kicks;   /* restarts of the local search from a kicked best sequence */
  uint64_t kick_wins;       /* of them, those that found a better sequence */
  uint64_t work_before_kicks; /* particle group steps (one group of one particle stepped once)
                                 before the restarts: tree, rollouts, first plan, first descent */
  uint64_t kick_work;         /* particle group steps of the restarts */
  double seconds;        /* wall-clock planning time */
  /* Where it went, in seconds on the monotonic clock whatever cfg.clock is
   * (diagnostics: docs/performance.md, "Where a decision's time goes"): the
   * first plan (greedy and standard sequences), the exact solution, the
   * tree search with its rollouts and replays, the local search's first
   * descent and its restarts. */
  double first_plan_seconds;
  double exact_seconds;
  double tree_seconds;
  double descent_seconds;
  double restart_seconds;
  int arena_full;        /* the search stopped expanding for lack of nodes */
  int deadline_hit;      /* the deadline ended the search: the tree search, the exact
                            solution or the local search (its restarts included) */
  int cancelled;         /* cfg.cancel ended the search */
  int exact;             /* the answer came from the exact solution (cfg.exact_sequences) */
  uint64_t tree_improved_at; /* the tree iterations run when the search last improved its best
                                sequence (0: the first plan was never beaten in the tree) */
  int first_plan_lossless; /* the first plan (greedy or standard) lost nothing, so it is an
                              optimum: no tree search beyond the root's children (with
                              explain) and no local search ran */
  int exact_complete;    /* with exact: every sequence was decided (the answer is the
                            optimum); 0 when the deadline or cancel cut it short */
  uint64_t exact_nodes;  /* with exact: sequence prefixes evaluated on all particles */
  uint64_t exact_leaves; /* whole sequences among them */
  uint64_t exact_pruned; /* prefixes not continued: they could not beat the best */
} rc_planner_stats_t;

typedef struct {
  int chosen;                           /* configuration (index) to apply now */
  size_t steps;                         /* remaining steps, the current one included */
  int plan[RC_MAX_STEPS];               /* see rc_answer_t; with MOST_VISITED the path is
                                           continued by the model's fallback */
  double predicted_risk[RC_MAX_STEPS];  /* step risk along the plan, full particle set */
  double predicted_summed_risk;
  double predicted_success;             /* fraction of particles never short on the plan */
  double predicted_steps_met;           /* expected steps of the plan before the first
                                           shortfall (steps when none is short) */
  double predicted_loss;                /* the objective's loss of the plan, full particle
                                           set, change penalties not included */
  size_t tree_depth;                    /* plan steps taken from tree nodes */
  double search_return;                 /* the search's return for the answer's sequence
                                           (rollout particles and integrator) */
  rc_planner_stats_t stats;
} rc_plan_t;

/* Plan from `root` (cfg->particles particles, the estimate at the start of
 * step `step` of `mission`), `previous` being the configuration applied in
 * the step before (for the change penalty; -1 for none). Uses `rng` for
 * every random draw. RC_E_DEADLINE if the deadline passed (RC_E_CANCELLED
 * if cfg.cancel was set) before any answer existed: before the first plan
 * (greedy_seed) was finished and the root's children existed; RC_E_SOLVER
 * if a transition failed; RC_E_INVALID_ARG for a step outside the mission,
 * a remaining step that allows no configuration (the scenario parser
 * refuses such systems), or weights that are negative, not finite or do not
 * sum to a positive finite total; RC_E_SIZE_MISMATCH for a set of the wrong
 * size. */
rc_status_t rc_planner_plan(rc_planner_t *planner, const rc_particles_t *root,
                            const rc_mission_t *mission, size_t step, int previous, rc_rng_t *rng,
                            rc_plan_t *out);

/* The reconfiguration constraints' history (constraints.h) before `step`
 * for the next rc_planner_plan only: the switches so far and each unit's
 * run in its state, so that the plan keeps to the system's minimum on and
 * off times and switch limit across decisions. history->last must be that
 * call's `previous` (else it returns RC_E_INVALID_ARG). Without it a plan
 * knows only `previous`: no switch counted yet, every unit in its state
 * long enough. Ignored by a system without constraints. RC_E_INVALID_ARG
 * for NULL or a configuration outside the list. */
rc_status_t rc_planner_set_history(rc_planner_t *planner, const rc_history_t *history);

/* One of the root's alternatives after a plan (rc_planner_root_alternatives). */
typedef struct {
  int configuration;        /* index of an allowed configuration of the first step */
  uint64_t visits;          /* iterations through the root's child for it (0: none) */
  double value;             /* their mean return (the search's value; NAN with no visits) */
  double continuation_risk; /* summed step risk, replayed on every particle, of the best
                               sequence the search evaluated that starts with it (for the
                               chosen one: the plan itself); NAN when it has none */
  double continuation_success; /* that sequence's probability of no shortfall (NAN: none) */
  double continuation_loss; /* its loss under the planner's objective, the quantity the
                               plan minimises, change penalties not included (NAN: none) */
  int continuation_exact;   /* 1: that sequence's return was known exactly during the
                               search; 0: only estimated on rollout particles */
  int chosen;               /* 1 for the plan's configuration */
} rc_alternative_t;

/* After a successful rc_planner_plan with cfg.explain set, the root's
 * alternatives, one per configuration the first step allows, in index
 * order, into out[0..cap-1] (out may be NULL when cap is 0). Returns how
 * many there are (which may exceed cap; only cap are written), or 0 when
 * explain is off, no plan succeeded yet, the last plan was cancelled
 * (cfg.cancel), or p is NULL. The replays run after the search, so with a
 * deadline they add to the decision's time. Reads what the plan
 * kept; allocates nothing. The visits sum to the plan's iterations. */
size_t rc_planner_root_alternatives(const rc_planner_t *p, rc_alternative_t *out, size_t cap);

#endif
