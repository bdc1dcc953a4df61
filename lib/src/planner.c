/* MCTSUP (planner.h, docs/planner.md): a Monte Carlo tree search in which
 * every node stands for a whole particle set. One iteration:
 * 1. select: from the root, follow UCT while a node has a child for every
 *    configuration its step allows;
 * 2. expand: add one untried allowed configuration, step the parent's
 *    states into the child and score the step (its reward is minus the
 *    weighted fraction of particles short, Eq. 9);
 * 3. roll out: continue to the mission's end with a rollout policy on a
 *    subsample; a sequence whose estimate comes close to the best is
 *    replayed on every particle, and only such exact returns choose the
 *    answer;
 * 4. back up: add the return to every node of the path.
 * The system is seen only through the model interface (model.h). States are
 * kept per group: a group's states depend only on that group's subsets
 * along the path (its history), so nodes with the same group history share
 * one pool entry, and a group that cannot fall short at a step is not
 * computed until something needs it. All memory is carved from the
 * caller's arena at create; planning allocates nothing. */

#include "reconf/planner.h"

#include "reconf/clock.h"

#include <assert.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "reconf/arena.h"

#include "exact.h"
#include "explain.h"
#include "greedy_seed.h"
#include "improve.h"
#include "objective.h"
#include "planner_job.h"

#define NO_NODE (-1)
#define ROOT 0
#define ALIGN 64

/* One tree node: the configuration that led here from the parent, the
 * statistics of the search, and the keys of its group states. Parameters
 * never change along the tree (Eq. 8), so they are not stored per node.
 * Children form a list in increasing configuration order. */
typedef struct {
  int32_t parent;
  int32_t first_child;
  int32_t next_sibling;
  int32_t slot;                  /* stored shortfall flags, or NO_NODE: recompute */
  uint64_t key[RC_MAX_GROUPS];   /* names the node's states of each group in its pool */
  uint32_t visits;
  uint16_t action;               /* configuration applied from the parent */
  uint16_t expanded;             /* children created so far */
  uint8_t depth;                 /* steps applied since the root */
  double value_sum;              /* sum of returns from this node on, its reward included */
  double best_return;            /* best of those returns */
  double reward;                 /* reward of the step into this node */
  double risk;                   /* step risk at this node, full particle set */
} node_t;

/* The states of one group for the nodes that keep them: entries of `dims`
 * state arrays of n doubles, found through an open-addressing table from
 * history key to entry (table_cap a power of two). */
typedef struct {
  size_t first_dim;
  size_t dims;
  unsigned radix;
  unsigned keyed_depth; /* keys are unique histories up to this depth */
  unsigned char *data;
  uint64_t *keys;
  int32_t *table;
  size_t entry_bytes;
  size_t cap;
  size_t count;
  size_t table_cap;
} pool_t;

/* What is known about one remaining step: its allowed configurations and
 * the groups that cannot fall short there with all their units running. */
typedef struct {
  uint16_t *allowed;
  size_t allowed_count;
  unsigned safe_all;
  uint16_t *candidates; /* for the balanced rollout (rollout.h) */
  size_t candidate_count;
} step_info_t;

struct rc_planner {
  rc_planner_config_t cfg;
  rc_model_t tree;
  rc_model_t rollout;
  size_t groups;
  size_t configurations;
  size_t state_dim;
  size_t param_dim;
  rc_particles_t work;    /* the state of node `work_node` (groups per work_valid) */
  rc_particles_t scratch; /* exact replays of rollouts and of the plan */
  rc_particles_t roll;    /* rollout particles */
  unsigned char *work_short; /* per particle: short on some step so far */
  unsigned char *scratch_short;
  unsigned char *roll_short;
  unsigned char *step_short; /* per particle: short on the step being scored */
  size_t *roll_picked;       /* source particle of each rollout particle */
  double point_state[RC_MAX_STATE_DIM]; /* rollout set's mean state */
  double point_param[RC_MAX_PARAM_DIM]; /* and mean parameters (once per rollout) */
  node_t *nodes;
  size_t node_cap;
  size_t node_count;
  pool_t pool[RC_MAX_GROUPS];
  unsigned char *slots; /* slot_cap flag slots of slot_bytes */
  size_t slot_bytes;
  size_t slot_cap;
  size_t slot_count;
  step_info_t info[RC_MAX_STEPS];
  uint16_t *allowed_store; /* 2 RC_MAX_STEPS lists of `configurations` entries */
  int32_t work_node;
  unsigned work_valid; /* bit g: work's states of group g are work_node's */
  size_t arena_used;
  size_t arena_size;
  /* per-search context */
  const rc_particles_t *root;
  const rc_mission_t *mission;
  size_t step0;
  size_t horizon;
  int previous;
  rc_rng_t *rng;
  rc_loss_weights_t loss; /* the objective's per-step weights (objective.h) */
  double return_min;
  double return_max;
  /* The best whole sequence evaluated so far: every transition is
   * deterministic given the root particles, so it is a real plan. */
  double best_total;
  uint16_t best_actions[RC_MAX_STEPS];
  size_t best_tree_depth;
  uint16_t rollout_actions[RC_MAX_STEPS]; /* the last rollout's, by depth */
  uint64_t group_steps;
  uint64_t steps_of_group[RC_MAX_GROUPS];
  uint64_t particle_steps;
  uint64_t reused_group_steps;
  uint64_t particle_group_steps; /* a group of one particle stepped once: the unit of
                                   improve_kick_share */
  uint64_t exact_replays;
  /* The bound behind the shortcuts holds for this root (skip_safe_groups and
   * the model's bound_holds): safe groups are neither computed for scoring
   * nor stepped in rollouts that do not need them. */
  int shortcuts;
  unsigned rollout_unneeded; /* groups rollouts neither step nor score */
  unsigned rollout_skip;     /* what prepare_steps found for rollout_unneeded; with
                                constraints each rollout starts from it and drops it when a
                                choice does not run those groups fully */
  rc_improver_t *improver;   /* with cfg.improve: local search on the best sequence */
  rc_greedy_seed_t *seeder;  /* with cfg.greedy_seed: the first best sequence */
  rc_exact_t *exact;         /* with cfg.exact_sequences: the exact solution of small problems */
  rc_improve_stats_t improve_stats;
  rc_exact_stats_t exact_stats;
  int solved_exactly;        /* this search's answer came from `exact` */
  int first_plan_lossless;   /* this search's first plan lost nothing: it is the answer */
  uint64_t iterations_done;  /* of this search's tree */
  uint64_t improved_at;      /* iterations_done when the best sequence last improved */
  rc_explain_t *explain;          /* with cfg.explain: best sequence per first configuration */
  rc_alternative_t *alternatives; /* with cfg.explain: the last plan's, `configurations` room */
  size_t alternative_count;       /* 0 until a plan succeeds */
  /* Reconfiguration constraints (constraints.h, docs/constraints.md): NULL
   * when the model has none, and then nothing below is used. What a node
   * allows depends on the path to it, so its list is filtered by the
   * history along the path on the way down. */
  const rc_constraints_t *cons;
  rc_history_t history;      /* the root's: the caller's, or the previous configuration alone */
  int history_given;         /* rc_planner_set_history was called for the next plan */
  rc_history_t leaf_history; /* the last descent's leaf */
  uint16_t *cons_lists;      /* 3 lists of `configurations`: a node's, a rollout step's and its
                                candidates */
};

/* --- Configuration --- */

void rc_planner_config_default(rc_planner_config_t *cfg, size_t particles) {
  assert(cfg != NULL);
  *cfg = (rc_planner_config_t){
      .particles = particles,
      .rollout_particles = particles < RC_DEFAULT_ROLLOUT_PARTICLES ? particles
                                                                   : RC_DEFAULT_ROLLOUT_PARTICLES,
      .iterations = 10000,
      .deadline_ms = 0.0,
      .exploration = 0.1,
      .rollout = RC_ROLLOUT_BALANCED,
      .objective = RC_OBJECTIVE_SUCCESS_THEN_STEPS,
      .change_penalty = 0.0,
      .max_stored_sets = SIZE_MAX,
      .answer = RC_ANSWER_BEST_SEQUENCE,
      .improve = RC_IMPROVE_LOCAL,
      .greedy_seed = 1,
      .search_share = 0.1,
      .improve_kicks = RC_MAX_IMPROVE_KICKS,
      .improve_kick_share = RC_DEFAULT_IMPROVE_KICK_SHARE,
      .improve_min_kicks = RC_DEFAULT_IMPROVE_MIN_KICKS,
      .exact_margin = 0.05,
      .share_group_states = 1,
      .skip_safe_groups = 1,
      .exact_sequences = RC_DEFAULT_EXACT_SEQUENCES,
      .stall_iterations = RC_DEFAULT_STALL_ITERATIONS,
  };
}

rc_status_t rc_planner_config_check(const rc_planner_config_t *cfg, const char **why) {
  const char *problem = NULL;
  if (cfg == NULL) {
    problem = "no configuration";
  } else if (cfg->particles == 0 || cfg->particles > RC_MAX_PARTICLES) {
    problem = "particles must be 1..100000";
  } else if (cfg->rollout_particles == 0 || cfg->rollout_particles > cfg->particles) {
    problem = "rollout particles must be 1..particles";
  } else if (cfg->iterations == 0 && !(cfg->deadline_ms > 0.0)) {
    problem = "a positive iteration budget or deadline is needed";
  } else if (!isfinite(cfg->deadline_ms) || cfg->deadline_ms < 0.0) {
    problem = "deadline must be finite and >= 0 ms";
  } else if (cfg->clock != NULL && cfg->clock->now_s == NULL) {
    problem = "a clock needs its now_s function";
  } else if (!isfinite(cfg->exploration) || cfg->exploration < 0.0) {
    problem = "exploration must be finite and >= 0";
  } else if (!isfinite(cfg->exact_margin) || cfg->exact_margin < 0.0) {
    problem = "exact margin must be finite and >= 0";
  } else if (!isfinite(cfg->change_penalty) || cfg->change_penalty < 0.0) {
    problem = "change penalty must be finite and >= 0";
  } else if (cfg->rollout >= RC_ROLLOUT_POLICIES) {
    problem = "unknown rollout policy";
  } else if (cfg->answer > RC_ANSWER_MOST_VISITED) {
    problem = "unknown answer rule";
  } else if (cfg->objective >= RC_OBJECTIVES) {
    problem = "unknown objective";
  } else if (cfg->improve > RC_IMPROVE_LOCAL) {
    problem = "unknown improvement";
  } else if (!isfinite(cfg->search_share) || cfg->search_share <= 0.0 ||
             cfg->search_share > 1.0) {
    problem = "search share must be in (0, 1]";
  } else if (cfg->improve_kicks > RC_MAX_IMPROVE_KICKS) {
    problem = "improve kicks must be 0..100000";
  } else if (cfg->improve_min_kicks > RC_MAX_IMPROVE_KICKS) {
    problem = "improve min kicks must be 0..100000";
  } else if (!isfinite(cfg->improve_kick_share) || cfg->improve_kick_share < 0.0 ||
             cfg->improve_kick_share > RC_MAX_IMPROVE_KICK_SHARE) {
    problem = "improve kick share must be 0..1000";
  } else if (cfg->exact_sequences > RC_MAX_EXACT_SEQUENCES) {
    problem = "exact sequences must be 0..1000000";
  }
  if (why != NULL) {
    *why = problem;
  }
  return problem ? RC_E_INVALID_ARG : RC_OK;
}


/* --- Layout --- */

static size_t align_up(size_t x) { return (x + ALIGN - 1) / ALIGN * ALIGN; }

static size_t set_bytes(const rc_model_t *m, size_t count) {
  return rc_particles_bytes_dims(m->state_dim, m->param_dim, count);
}

static size_t allowed_bytes(const rc_model_t *m) {
  return align_up(2 * RC_MAX_STEPS * m->ops->configurations(m->self) * sizeof(uint16_t));
}

static const rc_constraints_t *model_constraints(const rc_model_t *m) {
  return m->ops->constraints != NULL ? m->ops->constraints(m->self) : NULL;
}

static size_t constraint_bytes(const rc_model_t *m) {
  return model_constraints(m) != NULL
             ? align_up(3 * m->ops->configurations(m->self) * sizeof(uint16_t))
             : 0;
}

static size_t explain_bytes(const rc_planner_config_t *cfg, const rc_model_t *m) {
  const size_t configurations = m->ops->configurations(m->self);
  return cfg->explain ? rc_explain_bytes(configurations) +
                            align_up(configurations * sizeof(rc_alternative_t)) + ALIGN
                      : 0;
}

static int uses_exact(const rc_planner_config_t *cfg) {
  return cfg->exact_sequences > 0 && cfg->answer == RC_ANSWER_BEST_SEQUENCE;
}

static size_t fixed_bytes(const rc_planner_config_t *cfg, const rc_model_t *m) {
  return align_up(sizeof(struct rc_planner)) + 2 * set_bytes(m, cfg->particles) +
         set_bytes(m, cfg->rollout_particles) + 3 * align_up(cfg->particles) +
         align_up(cfg->rollout_particles) + align_up(cfg->rollout_particles * sizeof(size_t)) +
         allowed_bytes(m) + 12 * ALIGN +
         (cfg->improve == RC_IMPROVE_LOCAL ? rc_improver_bytes(m) : 0) +
         (cfg->greedy_seed ? rc_greedy_seed_bytes(m) : 0) + explain_bytes(cfg, m) +
         (uses_exact(cfg) ? rc_exact_bytes(m) : 0) +
         constraint_bytes(m);
}

static int model_ok(const rc_model_t *m) {
  return m != NULL && m->ops != NULL && m->state_dim <= RC_MAX_STATE_DIM &&
         m->param_dim <= RC_MAX_PARAM_DIM && m->ops->groups(m->self) >= 1 &&
         m->ops->groups(m->self) <= RC_MAX_GROUPS &&
         m->ops->configurations(m->self) >= 1 &&
         m->ops->configurations(m->self) <= RC_MAX_CONFIGURATIONS;
}

size_t rc_planner_min_bytes(const rc_planner_config_t *cfg, const rc_model_t *model) {
  if (rc_planner_config_check(cfg, NULL) != RC_OK || !model_ok(model)) {
    return 0;
  }
  return fixed_bytes(cfg, model) + (1 + model->ops->configurations(model->self)) * sizeof(node_t);
}

static int carve_set(rc_planner_t *p, rc_arena_t *arena, rc_particles_t *set, size_t count) {
  size_t bytes = rc_particles_bytes_dims(p->state_dim, p->param_dim, count);
  void *mem = rc_arena_alloc(arena, bytes, ALIGN);
  return mem != NULL &&
         rc_particles_init_dims(set, p->state_dim, p->param_dim, count, mem, bytes) == RC_OK;
}

/* Keys are base-radix histories; they stay unique while radix^depth < 2^63. */
static unsigned keyed_depth_for(unsigned radix) {
  unsigned depth = 0;
  for (uint64_t span = 1; span <= (UINT64_C(1) << 62) / radix; span *= radix) {
    depth++;
  }
  return depth;
}

static void carve_pool(rc_planner_t *p, rc_arena_t *arena, pool_t *pool, size_t cap) {
  size_t tcap = 1;
  while (tcap < 2 * cap) {
    tcap <<= 1;
  }
  pool->table = cap ? rc_arena_alloc(arena, tcap * sizeof(int32_t), ALIGN) : NULL;
  pool->keys = cap ? rc_arena_alloc(arena, cap * sizeof(uint64_t), ALIGN) : NULL;
  pool->data = cap ? rc_arena_alloc(arena, cap * pool->entry_bytes, ALIGN) : NULL;
  pool->cap = (pool->table && pool->keys && pool->data) ? cap : 0;
  pool->table_cap = pool->cap ? tcap : 0;
  (void)p;
}

/* Nodes first (as many as the iteration budget can create, at most half of
 * what is left), then the same number of entries, at most one per node, for
 * each group pool and for the flag slots, as many as fit. */
static void carve_tree(rc_planner_t *p, rc_arena_t *arena) {
  size_t left = rc_arena_remaining(arena, ALIGN);
  size_t want = p->cfg.iterations ? (size_t)p->cfg.iterations + 1 : SIZE_MAX / sizeof(node_t);
  size_t fit = left / 2 / sizeof(node_t);
  size_t min_nodes = 1 + p->configurations;
  p->node_cap = want < fit ? want : fit;
  p->node_cap = p->node_cap < min_nodes ? min_nodes : p->node_cap;
  p->node_cap = p->node_cap > INT32_MAX ? INT32_MAX : p->node_cap;
  p->nodes = rc_arena_alloc(arena, p->node_cap * sizeof(node_t), ALIGN);
  assert(p->nodes != NULL); /* guaranteed by the min_bytes check */

  /* The local search's store of group states: a quarter of what the nodes
   * left (it saves most of the local search's steps, docs/planner.md); the
   * pools and slots get the rest. */
  if (p->improver != NULL && p->cfg.share_group_states) {
    rc_improver_carve_recall(p->improver, arena, rc_arena_remaining(arena, ALIGN) / 4);
  }
  const size_t n = p->cfg.particles;
  p->slot_bytes = align_up(n);
  size_t per_entry = p->slot_bytes + ALIGN;
  for (size_t g = 0; g < p->groups; g++) {
    pool_t *pool = &p->pool[g];
    pool->dims = p->tree.ops->group_states(p->tree.self, g, &pool->first_dim);
    pool->radix = p->tree.ops->group_radix(p->tree.self, g);
    pool->keyed_depth = keyed_depth_for(pool->radix);
    pool->entry_bytes = align_up(pool->dims * n * sizeof(double));
    per_entry += pool->entry_bytes + sizeof(uint64_t) + 2 * sizeof(int32_t) + ALIGN;
  }
  size_t entries = rc_arena_remaining(arena, ALIGN) / per_entry;
  entries = entries < p->node_cap ? entries : p->node_cap;
  for (size_t g = 0; g < p->groups; g++) {
    carve_pool(p, arena, &p->pool[g], entries);
  }
  p->slot_cap = entries < p->cfg.max_stored_sets ? entries : p->cfg.max_stored_sets;
  p->slots = p->slot_cap ? rc_arena_alloc(arena, p->slot_cap * p->slot_bytes, ALIGN) : NULL;
  p->slot_cap = p->slots ? p->slot_cap : 0;
}

static rc_status_t check_create(const rc_planner_config_t *cfg, const rc_model_t *tree,
                                const rc_model_t *rollout, void *mem, size_t mem_size) {
  rc_status_t st = rc_planner_config_check(cfg, NULL);
  if (st == RC_OK && (!model_ok(tree) || !model_ok(rollout) || mem == NULL)) {
    st = RC_E_INVALID_ARG;
  }
  if (st == RC_OK && (tree->particles != cfg->particles ||
                      rollout->particles != cfg->rollout_particles ||
                      tree->state_dim != rollout->state_dim ||
                      tree->param_dim != rollout->param_dim)) {
    st = RC_E_SIZE_MISMATCH;
  }
  if (st == RC_OK && mem_size < rc_planner_min_bytes(cfg, tree)) {
    st = RC_E_NO_MEMORY;
  }
  return st;
}

rc_planner_t *rc_planner_create(const rc_planner_config_t *cfg, const rc_model_t *tree,
                                const rc_model_t *rollout, void *mem, size_t mem_size,
                                rc_status_t *status) {
  rc_status_t st = check_create(cfg, tree, rollout, mem, mem_size);
  if (status != NULL) {
    *status = st;
  }
  if (st != RC_OK) {
    return NULL;
  }
  rc_arena_t arena;
  rc_arena_init(&arena, mem, mem_size);
  rc_planner_t *p = rc_arena_alloc(&arena, sizeof *p, ALIGN);
  memset(p, 0, sizeof *p);
  p->cfg = *cfg;
  p->tree = *tree;
  p->rollout = *rollout;
  p->groups = tree->ops->groups(tree->self);
  p->configurations = tree->ops->configurations(tree->self);
  p->state_dim = tree->state_dim;
  p->param_dim = tree->param_dim;
  int ok = carve_set(p, &arena, &p->work, cfg->particles) &&
           carve_set(p, &arena, &p->scratch, cfg->particles) &&
           carve_set(p, &arena, &p->roll, cfg->rollout_particles);
  p->work_short = rc_arena_alloc(&arena, cfg->particles, ALIGN);
  p->scratch_short = rc_arena_alloc(&arena, cfg->particles, ALIGN);
  p->step_short = rc_arena_alloc(&arena, cfg->particles, ALIGN);
  p->roll_short = rc_arena_alloc(&arena, cfg->rollout_particles, ALIGN);
  p->roll_picked = rc_arena_alloc(&arena, cfg->rollout_particles * sizeof(size_t), ALIGN);
  p->allowed_store = rc_arena_alloc(&arena, allowed_bytes(tree), ALIGN);
  assert(ok && p->work_short && p->scratch_short && p->step_short && p->roll_short &&
         p->roll_picked && p->allowed_store); /* min_bytes ensures it */
  (void)ok;
  if (cfg->improve == RC_IMPROVE_LOCAL) {
    p->improver = rc_improver_create(tree, &arena);
    assert(p->improver != NULL); /* min_bytes ensures it */
  }
  if (cfg->greedy_seed) {
    p->seeder = rc_greedy_seed_create(tree, &arena);
    assert(p->seeder != NULL); /* min_bytes ensures it */
  }
  if (uses_exact(cfg)) {
    p->exact = rc_exact_create(tree, &arena);
    assert(p->exact != NULL); /* min_bytes ensures it */
  }
  if (cfg->explain) {
    p->explain = rc_explain_create(p->configurations, &arena);
    p->alternatives =
        rc_arena_alloc(&arena, p->configurations * sizeof(rc_alternative_t), ALIGN);
    assert(p->explain != NULL && p->alternatives != NULL); /* min_bytes ensures it */
  }
  p->cons = model_constraints(tree);
  if (p->cons != NULL) {
    p->cons_lists = rc_arena_alloc(&arena, constraint_bytes(tree), ALIGN);
    assert(p->cons_lists != NULL); /* min_bytes ensures it */
  }
  carve_tree(p, &arena);
  p->arena_used = arena.used;
  p->arena_size = mem_size;
  return p;
}

/* --- Steps and rewards --- */

/* What a step gives: the step risk (the paper), the weight of particles
 * short for the first time (the losses sum to 1 - P(success)) and of those
 * short on some step so far (they sum to the steps lost after the first
 * shortfall); the objective weighs them (objective.h). */
typedef struct {
  double risk;
  double first_short;
  double lost;
} step_outcome_t;

static double objective_loss(const rc_planner_t *p, const step_outcome_t *o) {
  return rc_objective_step_loss(&p->loss, o->risk, o->first_short, o->lost);
}

static unsigned all_groups(const rc_planner_t *p) { return (1u << p->groups) - 1u; }

/* The groups that must be scored at step t under `action`: all of them, less
 * those that cannot fall short there when the shortcuts apply. */
static unsigned scored_groups(const rc_planner_t *p, const rc_model_t *m, int action, size_t t) {
  unsigned mask = all_groups(p);
  for (size_t g = 0; p->shortcuts && g < p->groups; g++) {
    if (m->ops->group_safe(m->self, g, (size_t)action, p->mission, t)) {
      mask &= ~(1u << g);
    }
  }
  return mask;
}

/* Score `set` at the end of step t under `action`: its risk, and the
 * particles short for the first time (marked in `ever_short`). */
static step_outcome_t score_step(rc_planner_t *p, const rc_model_t *m, const rc_particles_t *set,
                                 unsigned char *ever_short, int action, size_t t,
                                 unsigned groups) {
  memset(p->step_short, 0, set->count);
  if (groups) {
    m->ops->mark_short(m->self, set, (size_t)action, p->mission, t, groups, p->step_short);
  }
  double short_w = 0.0, first_w = 0.0, lost_w = 0.0, total_w = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    total_w += set->weight[i];
    if (p->step_short[i]) {
      short_w += set->weight[i];
      first_w += ever_short[i] ? 0.0 : set->weight[i];
      ever_short[i] = 1;
    }
    lost_w += ever_short[i] ? set->weight[i] : 0.0;
  }
  return (step_outcome_t){.risk = total_w > 0.0 ? short_w / total_w : 0.0,
                          .first_short = total_w > 0.0 ? first_w / total_w : 0.0,
                          .lost = total_w > 0.0 ? lost_w / total_w : 0.0};
}

/* Step the groups in `groups` of `set` in place under `action` at step t. */
static rc_status_t step_groups(rc_planner_t *p, const rc_model_t *m, rc_particles_t *set,
                               int action, size_t t, unsigned groups) {
  for (size_t g = 0; g < p->groups; g++) {
    if ((groups >> g) & 1u) {
      rc_status_t st = m->ops->step_group(m->self, set, g, (size_t)action, p->mission, t);
      if (st != RC_OK) {
        return st;
      }
      p->group_steps++;
      p->steps_of_group[g]++;
      p->particle_group_steps += set->count;
    }
  }
  p->particle_steps += groups ? set->count : 0;
  return RC_OK;
}

static double change_cost(const rc_planner_t *p, int from, int to) {
  return from == to || from < 0 ? 0.0 : p->cfg.change_penalty;
}

static int previous_action(const rc_planner_t *p, const node_t *n) {
  return n->parent == NO_NODE ? p->previous : n->action;
}

/* --- States of nodes --- */

/* A node's key for group g: with sharing, the group's history, each step
 * appending the group's subset as a base-radix digit, unique up to the
 * pool's keyed depth; else (or deeper) a key of the node's own. */
#define OWN_KEY (UINT64_C(1) << 63)

static uint64_t key_for(const rc_planner_t *p, size_t g, int32_t parent, int action, int32_t id) {
  const node_t *n = &p->nodes[parent];
  const pool_t *pool = &p->pool[g];
  if (!p->cfg.share_group_states || n->depth + 1u > pool->keyed_depth ||
      (n->key[g] & OWN_KEY)) {
    return OWN_KEY | (uint64_t)id;
  }
  return n->key[g] * pool->radix + p->tree.ops->group_subset(p->tree.self, (size_t)action, g);
}

static size_t table_start(const pool_t *pool, uint64_t key) {
  uint64_t h = key * 0x9E3779B97F4A7C15ULL; /* Fibonacci hashing */
  return (size_t)(h >> 32) & (pool->table_cap - 1);
}

/* The pool entry holding `key`, or -1. */
static int32_t pool_find(const pool_t *pool, uint64_t key) {
  if (pool->table_cap == 0) {
    return -1;
  }
  for (size_t i = table_start(pool, key), probes = 0; probes < pool->table_cap;
       i = (i + 1) & (pool->table_cap - 1), probes++) {
    int32_t e = pool->table[i];
    if (e < 0 || pool->keys[e] == key) {
      return e;
    }
  }
  return -1;
}

static double *pool_entry(const pool_t *pool, int32_t e) {
  return (double *)(void *)(pool->data + (size_t)e * pool->entry_bytes);
}

/* Keep work's states of group g under `key` while the pool has room. */
static void pool_store(rc_planner_t *p, size_t g, uint64_t key) {
  pool_t *pool = &p->pool[g];
  if (pool->count >= pool->cap) {
    return;
  }
  for (size_t i = table_start(pool, key), probes = 0; probes < pool->table_cap;
       i = (i + 1) & (pool->table_cap - 1), probes++) {
    if (pool->table[i] >= 0) {
      continue;
    }
    int32_t e = (int32_t)pool->count++;
    pool->table[i] = e;
    pool->keys[e] = key;
    double *dst = pool_entry(pool, e);
    for (size_t d = 0; d < pool->dims; d++) {
      memcpy(dst + d * p->cfg.particles, p->work.state[pool->first_dim + d],
             p->cfg.particles * sizeof(double));
    }
    return;
  }
}

/* Work's states of group g from pool entry `e`, or the root's when e < 0. */
static void load_group(rc_planner_t *p, size_t g, int32_t e) {
  const pool_t *pool = &p->pool[g];
  const size_t n = p->cfg.particles;
  for (size_t d = 0; d < pool->dims; d++) {
    const double *src = e < 0 ? p->root->state[pool->first_dim + d] : pool_entry(pool, e) + d * n;
    memcpy(p->work.state[pool->first_dim + d], src, n * sizeof(double));
  }
  p->work_valid |= 1u << g;
}

/* Make work's states of group g those of p->work_node: from the nearest
 * ancestor whose states of g are known, step g down the path, keeping each
 * result in the pool. */
static rc_status_t ensure_group(rc_planner_t *p, size_t g) {
  if ((p->work_valid >> g) & 1u) {
    return RC_OK;
  }
  int32_t chain[RC_MAX_STEPS + 1];
  size_t len = 0;
  int32_t at = p->work_node;
  int32_t e = -1;
  while (at != ROOT && (e = pool_find(&p->pool[g], p->nodes[at].key[g])) < 0) {
    assert(len <= RC_MAX_STEPS);
    chain[len++] = at;
    at = p->nodes[at].parent;
  }
  load_group(p, g, at == ROOT ? -1 : e);
  while (len > 0) {
    const node_t *n = &p->nodes[chain[--len]];
    const size_t t = p->step0 + n->depth - 1;
    rc_status_t st = step_groups(p, &p->tree, &p->work, n->action, t, 1u << g);
    if (st != RC_OK) {
      p->work_valid &= ~(1u << g);
      return st;
    }
    pool_store(p, g, n->key[g]);
  }
  return RC_OK;
}

static rc_status_t ensure_groups(rc_planner_t *p, unsigned groups) {
  for (size_t g = 0; g < p->groups; g++) {
    if ((groups >> g) & 1u) {
      rc_status_t st = ensure_group(p, g);
      if (st != RC_OK) {
        return st;
      }
    }
  }
  return RC_OK;
}

/* Step work (the parent's states, p->work_node) into the child with keys
 * `key` under `action` at step t, and score it. A group whose child states
 * are in its pool is copied (bit for bit what stepping would give again);
 * one that cannot fall short at this step is left for later (lazy); the
 * others are stepped from the parent's states and kept. Leaves work_node
 * to the caller. */
static rc_status_t advance(rc_planner_t *p, const uint64_t *key, int action, size_t t,
                           step_outcome_t *o) {
  const unsigned scored = scored_groups(p, &p->tree, action, t);
  unsigned step_now = 0, reused = 0;
  int32_t entry[RC_MAX_GROUPS];
  for (size_t g = 0; g < p->groups; g++) {
    entry[g] = pool_find(&p->pool[g], key[g]);
    if (entry[g] >= 0) {
      reused |= 1u << g;
    } else if ((scored >> g) & 1u) {
      step_now |= 1u << g;
    }
  }
  rc_status_t st = ensure_groups(p, step_now);
  st = st ? st : step_groups(p, &p->tree, &p->work, action, t, step_now);
  if (st != RC_OK) {
    p->work_valid = 0;
    return st;
  }
  p->work_valid = step_now;
  for (size_t g = 0; g < p->groups; g++) {
    if ((reused >> g) & 1u) {
      load_group(p, g, entry[g]);
      p->reused_group_steps++;
    } else if ((step_now >> g) & 1u) {
      pool_store(p, g, key[g]);
    }
  }
  *o = score_step(p, &p->tree, &p->work, p->work_short, action, t, scored);
  return RC_OK;
}

static unsigned char *slot_at(const rc_planner_t *p, int32_t slot) {
  return p->slots + (size_t)slot * p->slot_bytes;
}

/* Keep work's shortfall flags in a slot while there is one. */
static void save_flags(rc_planner_t *p, node_t *n) {
  if (p->slot_count >= p->slot_cap) {
    n->slot = NO_NODE;
    return;
  }
  n->slot = (int32_t)p->slot_count++;
  memcpy(slot_at(p, n->slot), p->work_short, p->cfg.particles);
}

/* Start work at a node whose flags are known: the root (every state known)
 * or a node with a slot (states found lazily). */
static void load_node(rc_planner_t *p, int32_t node) {
  const size_t n = p->cfg.particles;
  if (node == ROOT) {
    for (size_t d = 0; d < p->state_dim; d++) {
      memcpy(p->work.state[d], p->root->state[d], n * sizeof(double));
    }
    memset(p->work_short, 0, n);
    p->work_valid = all_groups(p);
  } else {
    memcpy(p->work_short, slot_at(p, p->nodes[node].slot), n);
    p->work_valid = 0;
  }
  p->work_node = node;
}

/* Put the flags of `node` into work (its states follow on demand): from the
 * deepest ancestor with known flags, step down the path (transitions are
 * deterministic given the root). */
static rc_status_t materialize(rc_planner_t *p, int32_t node) {
  if (p->work_node == node) {
    return RC_OK;
  }
  int32_t chain[RC_MAX_STEPS + 1];
  size_t len = 0;
  int32_t at = node;
  while (at != ROOT && p->nodes[at].slot == NO_NODE) {
    assert(len < RC_MAX_STEPS);
    chain[len++] = at;
    at = p->nodes[at].parent;
  }
  load_node(p, at);
  while (len > 0) {
    const node_t *n = &p->nodes[chain[--len]];
    step_outcome_t o;
    rc_status_t st = advance(p, n->key, n->action, p->step0 + n->depth - 1, &o);
    if (st != RC_OK) {
      p->work_node = NO_NODE;
      return st;
    }
    p->work_node = chain[len];
  }
  return RC_OK;
}

/* --- Search --- */

static int32_t new_node(rc_planner_t *p, int32_t parent, int action, const uint64_t *key) {
  assert(p->node_count < p->node_cap);
  int32_t id = (int32_t)p->node_count++;
  node_t *n = &p->nodes[id];
  memset(n, 0, sizeof *n);
  n->parent = parent;
  n->first_child = NO_NODE;
  n->next_sibling = NO_NODE;
  n->slot = NO_NODE;
  for (size_t g = 0; g < p->groups; g++) {
    n->key[g] = key ? key[g] : 0;
  }
  n->best_return = -INFINITY;
  n->action = (uint16_t)(action < 0 ? 0 : action);
  n->depth = parent == NO_NODE ? 0 : (uint8_t)(p->nodes[parent].depth + 1);
  return id;
}

/* Link child `id` into its parent's list, which stays in configuration order. */
static void link_child(rc_planner_t *p, int32_t parent, int32_t id) {
  int32_t *at = &p->nodes[parent].first_child;
  while (*at != NO_NODE && p->nodes[*at].action < p->nodes[id].action) {
    at = &p->nodes[*at].next_sibling;
  }
  p->nodes[id].next_sibling = *at;
  *at = id;
}

/* The configurations a node at `depth` with history `h` allows, into *list:
 * its step's, less what the constraints forbid after h. */
static size_t node_allowed(const rc_planner_t *p, size_t depth, const rc_history_t *h,
                           const uint16_t **list) {
  const step_info_t *info = &p->info[depth];
  if (p->cons == NULL) {
    *list = info->allowed;
    return info->allowed_count;
  }
  *list = p->cons_lists;
  return rc_constraints_filter(p->cons, h, info->allowed, info->allowed_count, p->cons_lists);
}

static void push_history(const rc_planner_t *p, rc_history_t *h, int action) {
  if (p->cons != NULL) {
    rc_history_push(p->cons, h, action);
  }
}

/* The k-th configuration of `allowed` (node `n`'s) that has no child yet. */
static int untried_action(const rc_planner_t *p, const node_t *n, const uint16_t *allowed,
                          size_t count, uint32_t k) {
  int32_t child = n->first_child;
  for (size_t i = 0; i < count; i++) {
    const uint16_t a = allowed[i];
    while (child != NO_NODE && p->nodes[child].action < a) {
      child = p->nodes[child].next_sibling;
    }
    if (child != NO_NODE && p->nodes[child].action == a) {
      continue;
    }
    if (k-- == 0) {
      return a;
    }
  }
  assert(0 && "no untried action");
  return -1;
}

static int fully_expanded(const rc_planner_t *p, const node_t *n, const rc_history_t *h) {
  const uint16_t *list;
  return n->expanded >= node_allowed(p, n->depth, h, &list);
}

/* Pick an untried allowed configuration uniformly, expand it, and leave the
 * child's states in work (and its history in leaf_history, the node's on
 * entry). */
static rc_status_t expand(rc_planner_t *p, int32_t node, int32_t *child_out) {
  rc_status_t st = materialize(p, node);
  if (st != RC_OK) {
    return st;
  }
  node_t *n = &p->nodes[node];
  const uint16_t *allowed;
  const size_t count = node_allowed(p, n->depth, &p->leaf_history, &allowed);
  const uint32_t untried = (uint32_t)(count - n->expanded);
  const int action = untried_action(p, n, allowed, count, rc_rng_below(p->rng, untried));
  push_history(p, &p->leaf_history, action);
  uint64_t key[RC_MAX_GROUPS];
  for (size_t g = 0; g < p->groups; g++) {
    key[g] = key_for(p, g, node, action, (int32_t)p->node_count);
  }
  step_outcome_t o;
  st = advance(p, key, action, p->step0 + n->depth, &o);
  if (st != RC_OK) {
    p->work_node = NO_NODE;
    return st;
  }
  int32_t id = new_node(p, node, action, key);
  n = &p->nodes[node];
  link_child(p, node, id);
  n->expanded++;
  node_t *c = &p->nodes[id];
  c->risk = o.risk;
  c->reward = -objective_loss(p, &o) - change_cost(p, previous_action(p, n), action);
  save_flags(p, c);
  p->work_node = id;
  *child_out = id;
  return RC_OK;
}

/* --- Rollouts --- */

/* Systematic resampling of work into the rollout set (equal weights), and
 * the point estimate's parameters (they do not change along a rollout). */
static void draw_rollout_particles(rc_planner_t *p) {
  const size_t r = p->cfg.rollout_particles;
  rc_particles_t *dst = &p->roll;
  rc_status_t st = rc_particles_resample(dst, &p->work, r, p->rng, p->roll_picked);
  assert(st == RC_OK); /* sizes fixed at create, weights validated on input */
  (void)st;
  for (size_t k = 0; k < r; k++) {
    p->roll_short[k] = p->work_short[p->roll_picked[k]];
  }
  if (!rc_rollout_needs_point(p->cfg.rollout)) {
    return;
  }
  for (size_t d = 0; d < p->param_dim; d++) {
    double sum = 0.0;
    for (size_t k = 0; k < r; k++) {
      sum += dst->param[d][k];
    }
    p->point_param[d] = sum / (double)r;
  }
}

/* The rollout set's mean state of the groups the rollouts keep. */
static void update_point_state(rc_planner_t *p, unsigned groups) {
  for (size_t g = 0; g < p->groups; g++) {
    if ((groups >> g) & 1u) {
      const pool_t *pool = &p->pool[g];
      for (size_t d = pool->first_dim; d < pool->first_dim + pool->dims; d++) {
        p->point_state[d] = rc_particles_state_mean(&p->roll, d);
      }
    }
  }
}

/* With constraints, the view's lists narrowed to what history `h` admits;
 * the policy's choice is replaced when it is not admitted (the standard
 * policy's fallback may not be). */
static int constrained_choice(rc_planner_t *p, rc_rollout_view_t *view, const rc_history_t *h) {
  const size_t n = p->configurations;
  const uint16_t *step_allowed = view->allowed;
  const size_t step_count = view->allowed_count;
  view->allowed = p->cons_lists + n;
  view->allowed_count = rc_constraints_filter(p->cons, h, step_allowed, step_count,
                                              p->cons_lists + n);
  view->candidates = p->cons_lists + 2 * n;
  view->candidate_count = rc_rollout_candidates(view, p->cons_lists + 2 * n);
  const int c = rc_rollout_choose(p->cfg.rollout, view, p->rng);
  return rc_constraints_pick(p->cons, h, view->allowed, view->allowed_count, c);
}

static int rollout_choice(rc_planner_t *p, size_t d, unsigned kept, const rc_history_t *h) {
  const size_t t = p->step0 + d;
  if (rc_rollout_needs_point(p->cfg.rollout)) {
    update_point_state(p, kept);
  }
  rc_rollout_view_t view = {.model = &p->rollout,
                                  .mission = p->mission,
                                  .step = t,
                                  .allowed = p->info[d].allowed,
                                  .allowed_count = p->info[d].allowed_count,
                                  .safe_all = p->info[d].safe_all,
                                  .candidates = p->info[d].candidates,
                                  .candidate_count = p->info[d].candidate_count,
                                  .state = p->point_state,
                                  .param = p->point_param};
  if (p->cons != NULL) {
    return constrained_choice(p, &view, h);
  }
  return rc_rollout_choose(p->cfg.rollout, &view, p->rng);
}

/* One rollout step of `set` in place under `action` at step t: the groups
 * the rollouts keep, and scored as the tree scores. */
static rc_status_t rollout_step(rc_planner_t *p, const rc_model_t *m, rc_particles_t *set,
                                unsigned char *ever_short, int action, size_t t,
                                step_outcome_t *o) {
  const unsigned kept = all_groups(p) & ~p->rollout_unneeded;
  rc_status_t st = step_groups(p, m, set, action, t, kept);
  if (st != RC_OK) {
    return st;
  }
  *o = score_step(p, m, set, ever_short, action, t, scored_groups(p, m, action, t) & kept);
  return RC_OK;
}

/* Non-zero when configuration `c` runs every unit of the groups of `mask`. */
static int runs_fully(const rc_planner_t *p, int c, unsigned mask) {
  const rc_model_t *m = &p->rollout;
  for (size_t g = 0; g < p->groups; g++) {
    if (((mask >> g) & 1u) &&
        m->ops->group_subset(m->self, (size_t)c, g) != m->ops->group_radix(m->self, g) - 1u) {
      return 0;
    }
  }
  return 1;
}

/* One rollout (see rollout); *broke set when, with constraints, a choice
 * does not run the groups rollouts skip fully: its return is then unknown. */
static rc_status_t rollout_once(rc_planner_t *p, size_t depth, int last, double *ret,
                                int *broke) {
  *ret = 0.0;
  *broke = 0;
  const unsigned kept = all_groups(p) & ~p->rollout_unneeded;
  rc_status_t st = ensure_groups(p, kept);
  if (st != RC_OK) {
    return st;
  }
  draw_rollout_particles(p);
  rc_history_t h = p->leaf_history;
  for (size_t d = depth; d < p->horizon; d++) {
    const size_t t = p->step0 + d;
    const int action = rollout_choice(p, d, kept, &h);
    if (p->cons != NULL && !runs_fully(p, action, p->rollout_unneeded)) {
      *broke = 1;
      return RC_OK;
    }
    push_history(p, &h, action);
    p->rollout_actions[d] = (uint16_t)action;
    step_outcome_t o;
    st = rollout_step(p, &p->rollout, &p->roll, p->roll_short, action, t, &o);
    if (st != RC_OK) {
      return st;
    }
    *ret += -objective_loss(p, &o) - change_cost(p, last, action);
    last = action;
  }
  return RC_OK;
}

/* Return of the rollout policy from work (the state after `depth` steps,
 * `last` the configuration applied in the step before, leaf_history the
 * constraints' history) to the mission end. With constraints a rollout
 * first skips the groups rollouts would skip without them; when the rules
 * make it leave one of them partly off, that is no longer exact, and it
 * runs again with every group (and exact replays of it then step every
 * group too). */
static rc_status_t rollout(rc_planner_t *p, size_t depth, int last, double *ret) {
  *ret = 0.0;
  if (depth >= p->horizon) {
    return RC_OK;
  }
  if (p->cons != NULL) {
    p->rollout_unneeded = p->rollout_skip;
  }
  int broke = 0;
  rc_status_t st = rollout_once(p, depth, last, ret, &broke);
  if (st == RC_OK && broke) {
    p->rollout_unneeded = 0;
    st = rollout_once(p, depth, last, ret, &broke);
  }
  return st;
}

/* The return of the last rollout's configurations (p->rollout_actions from
 * `depth` on) on every particle of work, which is left as it is: the exact
 * value of a sequence whose rollout ran on a subsample. */
static rc_status_t exact_rollout_return(rc_planner_t *p, size_t depth, int last, double *ret) {
  *ret = 0.0;
  rc_status_t st = ensure_groups(p, all_groups(p) & ~p->rollout_unneeded);
  st = st ? st : rc_particles_copy(&p->scratch, &p->work);
  if (st != RC_OK) {
    return st;
  }
  memcpy(p->scratch_short, p->work_short, p->cfg.particles);
  p->exact_replays++;
  for (size_t d = depth; d < p->horizon; d++) {
    const size_t t = p->step0 + d;
    const int action = p->rollout_actions[d];
    step_outcome_t o;
    st = rollout_step(p, &p->tree, &p->scratch, p->scratch_short, action, t, &o);
    if (st != RC_OK) {
      return st;
    }
    *ret += -objective_loss(p, &o) - change_cost(p, last, action);
    last = action;
  }
  return RC_OK;
}

/* --- Selection and backup --- */

/* UCT with the exploration constant scaled to the range of returns seen. */
static int32_t select_child(const rc_planner_t *p, const node_t *n) {
  double range = p->return_max - p->return_min;
  double c = p->cfg.exploration * (range > 1e-9 ? range : 1e-9);
  double log_n = log((double)n->visits);
  double best = -INFINITY;
  int32_t best_id = NO_NODE;
  for (int32_t id = n->first_child; id != NO_NODE; id = p->nodes[id].next_sibling) {
    const node_t *ch = &p->nodes[id];
    double score = ch->value_sum / ch->visits + c * sqrt(log_n / ch->visits);
    if (score > best) {
      best = score;
      best_id = id;
    }
  }
  assert(best_id != NO_NODE);
  return best_id;
}

/* Add the return of this iteration to every node of the path: a node's
 * return is its own reward plus everything after it. The returns of the
 * root's children set the exploration scale. */
static void backpropagate(rc_planner_t *p, const int32_t *path, size_t len, double ret) {
  double g = ret;
  for (size_t k = len; k-- > 0;) {
    node_t *n = &p->nodes[path[k]];
    g += n->reward;
    n->visits++;
    n->value_sum += g;
    n->best_return = g > n->best_return ? g : n->best_return;
    if (k == 1) {
      p->return_min = g < p->return_min ? g : p->return_min;
      p->return_max = g > p->return_max ? g : p->return_max;
    }
  }
}

/* The rewards of the tree part of an iteration's path (root excluded). */
static double path_reward(const rc_planner_t *p, const int32_t *path, size_t len) {
  double total = 0.0;
  for (size_t k = 1; k < len; k++) {
    total += p->nodes[path[k]].reward;
  }
  return total;
}

/* The iteration's whole sequence: the tree path, then the rollout from its
 * leaf. */
static void path_sequence(const rc_planner_t *p, const int32_t *path, size_t len,
                          uint16_t *actions) {
  for (size_t k = 1; k < len; k++) {
    actions[k - 1] = p->nodes[path[k]].action;
  }
  for (size_t d = len - 1; d < p->horizon; d++) {
    actions[d] = p->rollout_actions[d];
  }
}

/* Keep the iteration's whole sequence if its exact return `total` is the
 * best so far. */
static void record_sequence(rc_planner_t *p, const int32_t *path, size_t len, double total) {
  if (!(total > p->best_total)) {
    return;
  }
  p->best_total = total;
  p->best_tree_depth = len - 1;
  path_sequence(p, path, len, p->best_actions);
  p->improved_at = p->iterations_done;
}

/* With cfg.explain, offer the iteration's sequence as its first
 * configuration's best (explain.h). */
static void offer_sequence(rc_planner_t *p, const int32_t *path, size_t len, double total,
                           int exact) {
  if (p->explain == NULL || len < 2) {
    return;
  }
  uint16_t actions[RC_MAX_STEPS];
  path_sequence(p, path, len, actions);
  rc_explain_record(p->explain, actions, total, exact);
}

/* Select down the tree, then expand one child (or, with the arena full,
 * only bring the leaf's states into work); *len is the path's length. */
static rc_status_t descend(rc_planner_t *p, int32_t *path, size_t *len) {
  int32_t node = ROOT;
  path[(*len)++] = node;
  p->leaf_history = p->history;
  while (p->nodes[node].depth < p->horizon &&
         fully_expanded(p, &p->nodes[node], &p->leaf_history)) {
    node = select_child(p, &p->nodes[node]);
    path[(*len)++] = node;
    push_history(p, &p->leaf_history, p->nodes[node].action);
  }
  if (p->nodes[node].depth >= p->horizon) {
    return RC_OK;
  }
  if (p->node_count >= p->node_cap) {
    return materialize(p, node); /* arena full: evaluate the leaf by rollout only */
  }
  int32_t child;
  rc_status_t st = expand(p, node, &child);
  if (st == RC_OK) {
    path[(*len)++] = child;
  }
  return st;
}

/* One iteration: select, expand, roll out, back up. */
static rc_status_t iterate(rc_planner_t *p) {
  int32_t path[RC_MAX_STEPS + 2];
  size_t len = 0;
  rc_status_t st = descend(p, path, &len);
  const node_t *leaf = &p->nodes[path[len - 1]];
  double ret = 0.0;
  if (st == RC_OK && leaf->depth < p->horizon) {
    st = rollout(p, leaf->depth, previous_action(p, leaf), &ret);
  }
  if (st != RC_OK) {
    return st;
  }
  /* With rollouts on a subsample their return is an estimate: it guides the
   * search, but a sequence is a candidate answer only with its exact return,
   * computed when the estimate comes within exact_margin of the best. */
  const double tree_reward = path_reward(p, path, len);
  int exact = p->cfg.rollout_particles == p->cfg.particles;
  if (!exact && p->cfg.answer == RC_ANSWER_BEST_SEQUENCE &&
      tree_reward + ret > p->best_total - p->cfg.exact_margin) {
    st = exact_rollout_return(p, leaf->depth, previous_action(p, leaf), &ret);
    if (st != RC_OK) {
      return st;
    }
    exact = 1;
  }
  if (exact) {
    record_sequence(p, path, len, tree_reward + ret);
  }
  offer_sequence(p, path, len, tree_reward + ret, exact);
  backpropagate(p, path, len, ret);
  return RC_OK;
}

/* --- The plan --- */

static int32_t most_visited_child(const rc_planner_t *p, const node_t *n) {
  int32_t best = NO_NODE;
  for (int32_t id = n->first_child; id != NO_NODE; id = p->nodes[id].next_sibling) {
    const node_t *c = &p->nodes[id];
    const node_t *b = best == NO_NODE ? NULL : &p->nodes[best];
    if (b == NULL || c->visits > b->visits ||
        (c->visits == b->visits && c->value_sum / c->visits > b->value_sum / b->visits)) {
      best = id;
    }
  }
  return best;
}

/* The answer's configurations: the best whole sequence, or the most visited
 * path continued by the model's fallback. */
static void answer_actions(rc_planner_t *p, rc_plan_t *out) {
  if (p->cfg.answer == RC_ANSWER_BEST_SEQUENCE) {
    for (size_t d = 0; d < p->horizon; d++) {
      out->plan[d] = p->best_actions[d];
    }
    out->tree_depth = p->best_tree_depth;
    out->search_return = p->best_total;
    return;
  }
  int32_t node = ROOT;
  size_t k = 0;
  int32_t first = NO_NODE;
  for (int32_t next; (next = most_visited_child(p, &p->nodes[node])) != NO_NODE; node = next) {
    first = first == NO_NODE ? next : first;
    out->plan[k++] = p->nodes[next].action;
  }
  out->tree_depth = k;
  rc_history_t h = p->history;
  for (size_t d = 0; p->cons != NULL && d < k; d++) {
    rc_history_push(p->cons, &h, out->plan[d]);
  }
  for (; k < p->horizon; k++) {
    out->plan[k] = p->tree.ops->fallback(p->tree.self, p->step0 + k);
    if (p->cons != NULL) {
      out->plan[k] = rc_constraints_pick(p->cons, &h, p->info[k].allowed,
                                         p->info[k].allowed_count, out->plan[k]);
      rc_history_push(p->cons, &h, out->plan[k]);
    }
  }
  out->search_return = p->nodes[first].value_sum / p->nodes[first].visits;
}

/* What an exact replay of a whole sequence gives besides its step risks. */
typedef struct {
  double summed_risk; /* sum of the step risks */
  double success;     /* share of the particle weight never short */
  double steps_met;   /* expected steps met before the first shortfall */
  double loss;        /* the objective's loss, change penalties not included */
} replay_totals_t;

/* Replay plan[0..horizon-1] from the root on every particle (every group
 * stepped and scored): each step's risk into risk[] (if not NULL), the
 * totals into *tot. */
static rc_status_t replay_exact(rc_planner_t *p, const int *plan, double *risk,
                                replay_totals_t *tot) {
  rc_status_t st = rc_particles_copy(&p->scratch, p->root);
  memset(p->scratch_short, 0, p->cfg.particles);
  double success_loss = 0.0, lost_steps = 0.0;
  *tot = (replay_totals_t){0.0, 0.0, 0.0, 0.0};
  for (size_t d = 0; st == RC_OK && d < p->horizon; d++) {
    const size_t t = p->step0 + d;
    step_outcome_t o = {0.0, 0.0, 0.0};
    st = step_groups(p, &p->tree, &p->scratch, plan[d], t, all_groups(p));
    if (st == RC_OK) {
      o = score_step(p, &p->tree, &p->scratch, p->scratch_short, plan[d], t, all_groups(p));
    }
    if (risk != NULL) {
      risk[d] = o.risk;
    }
    tot->summed_risk += o.risk;
    success_loss += o.first_short;
    lost_steps += o.lost;
    tot->loss += objective_loss(p, &o);
  }
  tot->success = 1.0 - success_loss;
  tot->steps_met = (double)p->horizon - lost_steps;
  return st;
}

/* The answer, replayed on every particle so risk and success are
 * consistent. */
static rc_status_t extract_plan(rc_planner_t *p, rc_plan_t *out) {
  answer_actions(p, out);
  replay_totals_t tot;
  rc_status_t st = replay_exact(p, out->plan, out->predicted_risk, &tot);
  out->predicted_summed_risk = tot.summed_risk;
  out->predicted_success = tot.success;
  out->predicted_steps_met = tot.steps_met;
  out->predicted_loss = tot.loss;
  out->chosen = out->plan[0];
  return st;
}

static int cancel_requested(const rc_planner_t *p) {
  return p->cfg.cancel != NULL && atomic_load_explicit(p->cfg.cancel, memory_order_relaxed);
}

/* With an iteration budget too, the tree search's share of the deadline is
 * at least this: the budget and the stall bound the tree already, and the
 * deadline is a safety bound there (the apps' default), so it must not cut
 * a tree that its iterations would let finish; on a machine slow enough for
 * it to bind, the time is split evenly between finding a start and
 * improving it. */
#define TREE_SHARE_WITH_ITERATIONS 0.5

/* With an improvement to follow, the tree search gets search_share of the
 * deadline (at least TREE_SHARE_WITH_ITERATIONS with an iteration budget)
 * and the local search the rest. */
static double search_deadline_ms(const rc_planner_t *p) {
  if (!p->improver || p->cfg.answer != RC_ANSWER_BEST_SEQUENCE) {
    return p->cfg.deadline_ms;
  }
  const double share = p->cfg.iterations ? fmax(p->cfg.search_share, TREE_SHARE_WITH_ITERATIONS)
                                         : p->cfg.search_share;
  return p->cfg.deadline_ms * share;
}

/* Seconds on the planner's clock since start_s. */
static double elapsed_s(const rc_planner_t *p, double start_s) {
  return rc_clock_now_s(p->cfg.clock) - start_s;
}

static int budget_left(const rc_planner_t *p, uint64_t done, double start_s, int *deadline_hit) {
  if (p->cfg.iterations && done >= p->cfg.iterations) {
    return 0;
  }
  if (p->cfg.stall_iterations && done - p->improved_at >= p->cfg.stall_iterations) {
    return 0; /* the tree has stopped finding better sequences */
  }
  if (p->cfg.deadline_ms > 0.0 && elapsed_s(p, start_s) * 1000.0 >= search_deadline_ms(p)) {
    *deadline_hit = 1;
    return 0;
  }
  return 1;
}

/* The allowed configurations and safe groups of every remaining step, and
 * the groups rollouts can do without. Fails when a step allows nothing. */
static rc_status_t prepare_steps(rc_planner_t *p) {
  rc_rollout_view_t views[RC_MAX_STEPS];
  for (size_t d = 0; d < p->horizon; d++) {
    const size_t t = p->step0 + d;
    step_info_t *info = &p->info[d];
    info->allowed = p->allowed_store + d * p->configurations;
    info->allowed_count = p->tree.ops->allowed(p->tree.self, t, info->allowed);
    if (info->allowed_count == 0) {
      return RC_E_INVALID_ARG;
    }
    if (d == 0 && p->cons != NULL) { /* the root's history is known: its own list */
      info->allowed_count = rc_constraints_filter(p->cons, &p->history, info->allowed,
                                                  info->allowed_count, info->allowed);
    }
    /* A policy input, not a shortcut: the same with the shortcuts on or off. */
    info->safe_all =
        rc_rollout_safe_all(&p->tree, p->mission, t, info->allowed, info->allowed_count);
    views[d] = (rc_rollout_view_t){.model = &p->rollout,
                                   .mission = p->mission,
                                   .step = t,
                                   .allowed = info->allowed,
                                   .allowed_count = info->allowed_count,
                                   .safe_all = info->safe_all};
    info->candidates = p->allowed_store + (RC_MAX_STEPS + d) * p->configurations;
    info->candidate_count = rc_rollout_candidates(&views[d], info->candidates);
    views[d].candidates = info->candidates;
    views[d].candidate_count = info->candidate_count;
  }
  p->rollout_unneeded =
      p->shortcuts ? rc_rollout_unneeded_groups(p->cfg.rollout, views, p->horizon) : 0u;
  p->rollout_unneeded &= all_groups(p);
  p->rollout_skip = p->rollout_unneeded; /* with constraints, checked rollout by rollout */
  return RC_OK;
}

static rc_status_t reset_search(rc_planner_t *p, const rc_particles_t *root,
                                const rc_mission_t *mission, size_t step, int previous,
                                rc_rng_t *rng) {
  p->root = root;
  p->mission = mission;
  p->step0 = step;
  p->horizon = mission->steps - step;
  p->loss = rc_objective_weights(p->cfg.objective, root, p->horizon);
  p->previous = previous;
  if (!p->history_given) {
    rc_history_start(&p->history, previous);
  }
  p->history_given = 0;
  p->rng = rng;
  p->node_count = 0;
  p->slot_count = 0;
  p->return_min = INFINITY;
  p->return_max = -INFINITY;
  p->best_total = -INFINITY;
  p->best_tree_depth = 0;
  p->group_steps = 0;
  memset(p->steps_of_group, 0, sizeof p->steps_of_group);
  p->particle_steps = 0;
  p->reused_group_steps = 0;
  p->particle_group_steps = 0;
  p->exact_replays = 0;
  memset(&p->improve_stats, 0, sizeof p->improve_stats);
  memset(&p->exact_stats, 0, sizeof p->exact_stats);
  p->solved_exactly = 0;
  p->first_plan_lossless = 0;
  p->iterations_done = 0;
  p->improved_at = 0;
  for (size_t g = 0; g < p->groups; g++) {
    pool_t *pool = &p->pool[g];
    pool->count = 0;
    for (size_t i = 0; i < pool->table_cap; i++) {
      pool->table[i] = -1;
    }
  }
  p->shortcuts = p->cfg.skip_safe_groups && p->tree.ops->bound_holds(p->tree.self, root);
  rc_status_t st = prepare_steps(p);
  if (st != RC_OK) {
    return st;
  }
  st = rc_particles_copy(&p->work, root); /* parameters once per search */
  assert(st == RC_OK);
  memset(p->work_short, 0, p->cfg.particles);
  p->work_node = NO_NODE;
  p->work_valid = 0;
  new_node(p, NO_NODE, -1, NULL);
  p->alternative_count = 0;
  if (p->explain != NULL) {
    rc_explain_reset(p->explain, p->horizon);
  }
  return RC_OK;
}

static int root_open(const rc_planner_t *p) {
  return !fully_expanded(p, &p->nodes[ROOT], &p->history);
}

/* The search's problem as the sequence modules (improve.h, greedy_seed.h)
 * see it; `allowed` and `allowed_count` have room for the horizon. */
static rc_improve_problem_t sequence_problem(const rc_planner_t *p, double start_s,
                                             const uint16_t **allowed, size_t *allowed_count) {
  for (size_t d = 0; d < p->horizon; d++) {
    allowed[d] = p->info[d].allowed;
    allowed_count[d] = p->info[d].allowed_count;
  }
  return (rc_improve_problem_t){
      .root = p->root,
      .mission = p->mission,
      .step0 = p->step0,
      .horizon = p->horizon,
      .allowed = allowed,
      .allowed_count = allowed_count,
      .objective = p->cfg.objective,
      .loss = p->loss,
      .change_penalty = p->cfg.change_penalty,
      .previous = p->previous,
      .deadline_s = p->cfg.deadline_ms > 0.0 ? start_s + p->cfg.deadline_ms / 1000.0 : 0.0,
      .clock = p->cfg.clock,
      .cancel = p->cfg.cancel,
      .kicks = p->cfg.improve_kicks,
      .min_kicks = p->cfg.improve_min_kicks,
      .rng = p->rng,
      /* A deadline alone is the budget: the restarts use what is left of it. */
      .kick_share = p->cfg.iterations ? p->cfg.improve_kick_share : 0.0,
      .work_before = p->particle_group_steps,
      .constraints = p->cons,
      .history = &p->history,
      .skip_safe = p->shortcuts,
  };
}

/* The better of the greedy sequence and the model's fallback (the standard
 * configuration), exact on all particles, as the first best sequence: the
 * search and the local search start from a plan that owes nothing to the
 * rollout policy, and the answer is never worse than either. */
static rc_status_t seed_best(rc_planner_t *p, double start_s) {
  if (p->seeder == NULL || p->cfg.answer != RC_ANSWER_BEST_SEQUENCE) {
    return RC_OK;
  }
  const uint16_t *allowed[RC_MAX_STEPS];
  size_t allowed_count[RC_MAX_STEPS];
  const rc_improve_problem_t prob = sequence_problem(p, start_s, allowed, allowed_count);
  double ret;
  uint64_t steps = 0;
  uint16_t greedy[RC_MAX_STEPS];
  rc_status_t st = rc_greedy_seed_run(p->seeder, &prob, greedy, &ret, &steps);
  if (st == RC_OK) {
    p->best_total = ret;
    p->best_tree_depth = 0;
    memcpy(p->best_actions, greedy, p->horizon * sizeof *greedy);
    if (p->explain != NULL) {
      rc_explain_record(p->explain, greedy, ret, 1);
    }
  }
  uint16_t fallback[RC_MAX_STEPS];
  for (size_t d = 0; d < p->horizon; d++) {
    const int c = p->tree.ops->fallback(p->tree.self, p->step0 + d);
    fallback[d] = (uint16_t)(c >= 0 ? c : p->info[d].allowed[0]);
  }
  if (p->cons != NULL) { /* where the rules forbid it: stay, or the first admitted */
    rc_constraints_repair(p->cons, &p->history, fallback, p->horizon, allowed, allowed_count);
  }
  st = st ? st : rc_greedy_seed_replay(p->seeder, &prob, fallback, &ret, &steps);
  if (st == RC_OK && ret > p->best_total) {
    p->best_total = ret;
    memcpy(p->best_actions, fallback, p->horizon * sizeof *fallback);
  }
  if (st == RC_OK && p->explain != NULL) {
    rc_explain_record(p->explain, fallback, ret, 1);
  }
  p->group_steps += steps;
  p->particle_steps += steps * p->cfg.particles;
  p->particle_group_steps += steps * p->cfg.particles;
  /* A deadline that passes first leaves whatever was finished as the best. */
  return st == RC_E_DEADLINE ? RC_OK : st;
}

/* Local search on the best sequence (improve.h), until it finds nothing
 * better or the deadline passes. Its exact return replaces the search's. */
static rc_status_t improve_best(rc_planner_t *p, double start_s) {
  memset(&p->improve_stats, 0, sizeof p->improve_stats);
  if (p->improver == NULL || p->cfg.answer != RC_ANSWER_BEST_SEQUENCE ||
      !isfinite(p->best_total)) {
    return RC_OK;
  }
  const uint16_t *allowed[RC_MAX_STEPS];
  size_t allowed_count[RC_MAX_STEPS];
  const rc_improve_problem_t prob = sequence_problem(p, start_s, allowed, allowed_count);
  uint16_t before[RC_MAX_STEPS];
  memcpy(before, p->best_actions, p->horizon * sizeof *before);
  rc_status_t st = rc_improver_run(p->improver, &prob, p->best_actions, &p->best_total,
                                   &p->improve_stats);
  p->group_steps += p->improve_stats.group_steps;
  p->particle_steps += p->improve_stats.particle_steps;
  p->particle_group_steps += p->improve_stats.particle_steps;
  /* The plan's steps still taken from the tree: those before the first change. */
  size_t same = 0;
  while (same < p->horizon && before[same] == p->best_actions[same]) {
    same++;
  }
  p->best_tree_depth = same < p->best_tree_depth ? same : p->best_tree_depth;
  return st;
}

/* When what remains is small enough to enumerate (exact.h), its optimum:
 * from the first plan, every sequence the bound cannot rule out is
 * evaluated on all particles. *solved is set when the solver took the
 * problem; the tree search and the local search are then not run. */
static rc_status_t solve_exactly(rc_planner_t *p, double start_s, int *solved) {
  *solved = 0;
  if (p->exact == NULL) {
    return RC_OK;
  }
  const uint16_t *allowed[RC_MAX_STEPS];
  size_t allowed_count[RC_MAX_STEPS];
  const rc_improve_problem_t prob = sequence_problem(p, start_s, allowed, allowed_count);
  /* With an iteration budget, never more nodes than the search would expand. */
  if (!rc_exact_applies(p->exact, &prob, p->cfg.exact_sequences, p->cfg.iterations)) {
    return RC_OK;
  }
  *solved = 1;
  p->solved_exactly = 1;
  rc_status_t st = rc_exact_solve(p->exact, &prob, p->explain, p->best_actions, &p->best_total,
                                  &p->exact_stats);
  p->best_tree_depth = 0;
  p->group_steps += p->exact_stats.group_steps;
  p->particle_steps += p->exact_stats.particle_steps;
  p->particle_group_steps += p->exact_stats.particle_steps;
  if (st == RC_OK && !isfinite(p->best_total)) { /* stopped before any sequence was whole */
    st = cancel_requested(p) ? RC_E_CANCELLED : RC_E_DEADLINE;
  }
  return st;
}

/* --- The root's alternatives (cfg.explain) --- */

static const node_t *root_child(const rc_planner_t *p, int action) {
  for (int32_t id = p->nodes[ROOT].first_child; id != NO_NODE; id = p->nodes[id].next_sibling) {
    if (p->nodes[id].action == action) {
      return &p->nodes[id];
    }
  }
  return NULL;
}

/* One alternative per configuration the first step allows: the search's
 * statistics of its root child and the exact summed risk, success and
 * objective's loss of the best sequence kept for it (the plan itself for the
 * chosen one). */
static rc_status_t explain_root(rc_planner_t *p, const rc_plan_t *plan) {
  const step_info_t *info = &p->info[0];
  for (size_t k = 0; k < info->allowed_count; k++) {
    const int c = info->allowed[k];
    const node_t *child = root_child(p, c);
    const uint16_t *seq = rc_explain_sequence(p->explain, (size_t)c);
    rc_alternative_t *a = &p->alternatives[k];
    *a = (rc_alternative_t){.configuration = c,
                            .visits = child ? child->visits : 0,
                            .value = child && child->visits ? child->value_sum / child->visits
                                                            : NAN,
                            .continuation_risk = NAN,
                            .continuation_success = NAN,
                            .continuation_loss = NAN,
                            .chosen = c == plan->chosen};
    if (a->chosen) {
      a->continuation_risk = plan->predicted_summed_risk;
      a->continuation_success = plan->predicted_success;
      a->continuation_loss = plan->predicted_loss;
      a->continuation_exact = 1;
      continue;
    }
    if (seq == NULL) {
      continue;
    }
    int actions[RC_MAX_STEPS];
    for (size_t d = 0; d < p->horizon; d++) {
      actions[d] = seq[d];
    }
    replay_totals_t tot;
    rc_status_t st = replay_exact(p, actions, NULL, &tot);
    if (st != RC_OK) {
      return st;
    }
    a->continuation_risk = tot.summed_risk;
    a->continuation_success = tot.success;
    a->continuation_loss = tot.loss;
    a->continuation_exact = rc_explain_exact(p->explain, (size_t)c);
  }
  p->alternative_count = info->allowed_count;
  return RC_OK;
}

rc_status_t rc_planner_set_history(rc_planner_t *p, const rc_history_t *history) {
  if (p == NULL || history == NULL || history->last >= (int)p->configurations) {
    return RC_E_INVALID_ARG;
  }
  p->history = *history;
  p->history_given = 1;
  return RC_OK;
}

size_t rc_planner_root_alternatives(const rc_planner_t *p, rc_alternative_t *out, size_t cap) {
  if (p == NULL || (out == NULL && cap > 0)) {
    return 0;
  }
  const size_t n = p->alternative_count;
  if (n > 0 && cap > 0) {
    memcpy(out, p->alternatives, (n < cap ? n : cap) * sizeof *out);
  }
  return n;
}

static void fill_stats(const rc_planner_t *p, uint64_t done, double start_s, int deadline_hit,
                       rc_planner_stats_t *s) {
  size_t group_sets = 0, group_capacity = 0;
  for (size_t g = 0; g < p->groups; g++) {
    group_sets += p->pool[g].count;
    group_capacity += p->pool[g].cap;
  }
  *s = (rc_planner_stats_t){
      .iterations = done,
      .nodes = p->node_count,
      .node_capacity = p->node_cap,
      .stored_sets = p->slot_count,
      .set_capacity = p->slot_cap,
      .group_sets = group_sets,
      .group_capacity = group_capacity,
      .arena_bytes = p->arena_used,
      .arena_size = p->arena_size,
      .group_steps = p->group_steps,
      .reused_group_steps = p->reused_group_steps,
      .rollout_skipped_groups = p->rollout_skip,
      .exact_replays = p->exact_replays,
      .particle_steps = p->particle_steps,
      .seconds = elapsed_s(p, start_s),
      .arena_full = p->node_count >= p->node_cap,
      .deadline_hit = deadline_hit,
      .improve_trials = p->improve_stats.trials,
      .improvements = p->improve_stats.improvements,
      .improve_skipped = p->improve_stats.skipped,
      .improve_kicks = p->improve_stats.kicks,
      .kick_wins = p->improve_stats.kick_wins,
      .work_before_kicks = p->particle_group_steps - p->improve_stats.kick_work,
      .kick_work = p->improve_stats.kick_work,
      .exact = p->solved_exactly,
      .tree_improved_at = p->improved_at,
      .first_plan_lossless = p->first_plan_lossless,
      .exact_complete = p->exact_stats.complete,
      .exact_nodes = p->exact_stats.nodes,
      .exact_leaves = p->exact_stats.leaves,
      .exact_pruned = p->exact_stats.pruned,
  };
  memcpy(s->steps_of_group, p->steps_of_group, sizeof s->steps_of_group);
}

/* Weights the search can use: each finite and >= 0, their sum positive and
 * finite (the rule the LCM adapter applies to a message's weights). The
 * rollouts resample them, which fails on any other. */
static int weights_ok(const rc_particles_t *set) {
  double total = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    if (!isfinite(set->weight[i]) || set->weight[i] < 0.0) {
      return 0;
    }
    total += set->weight[i];
  }
  return total > 0.0 && isfinite(total);
}

rc_status_t rc_planner_plan(rc_planner_t *p, const rc_particles_t *root,
                            const rc_mission_t *mission, size_t step, int previous, rc_rng_t *rng,
                            rc_plan_t *out) {
  return rc_planner_plan_from(p, root, mission, step, previous, rng,
                              rc_clock_now_s(p != NULL ? p->cfg.clock : NULL), out);
}

rc_status_t rc_planner_plan_from(rc_planner_t *p, const rc_particles_t *root,
                                 const rc_mission_t *mission, size_t step, int previous,
                                 rc_rng_t *rng, double start_s, rc_plan_t *out) {
  if (p == NULL || root == NULL || mission == NULL || rng == NULL || out == NULL ||
      step >= mission->steps || mission->steps > RC_MAX_STEPS ||
      previous >= (int)p->configurations) {
    return RC_E_INVALID_ARG;
  }
  if (root->count != p->cfg.particles || root->state_dim != p->state_dim ||
      root->param_dim != p->param_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  if (!weights_ok(root)) {
    return RC_E_INVALID_ARG;
  }
  if (p->history_given && p->cons != NULL && p->history.last != previous) {
    p->history_given = 0;
    return RC_E_INVALID_ARG;
  }
  memset(out, 0, sizeof *out);
  rc_status_t st = reset_search(p, root, mission, step, previous, rng);
  double phase_s[4]; /* the phases' ends on the monotonic clock (stats) */
  phase_s[0] = rc_clock_now_s(NULL);
  st = st ? st : seed_best(p, start_s);
  phase_s[1] = rc_clock_now_s(NULL);
  int solved = 0;
  st = st ? st : solve_exactly(p, start_s, &solved);
  phase_s[2] = rc_clock_now_s(NULL);
  /* Returns are never positive, so a first plan that loses nothing is an
   * optimum no search can improve: the tree grows only the root's children
   * then (the alternatives explain reports; with explain off too, so that
   * explain changes no draw and no later decision), and the local search
   * does not run. */
  const int lossless = st == RC_OK && !solved && p->cfg.answer == RC_ANSWER_BEST_SEQUENCE &&
                       p->best_total >= 0.0;
  p->first_plan_lossless = lossless;
  out->steps = p->horizon;
  uint64_t done = 0;
  int deadline_hit = solved && !p->exact_stats.complete && !cancel_requested(p);
  /* The root's children come first whatever the budget: they are the answer. */
  int cancelled = solved ? cancel_requested(p) : 0;
  while (st == RC_OK && !solved &&
         (root_open(p) || (!lossless && budget_left(p, done, start_s, &deadline_hit)))) {
    if ((cancelled = cancel_requested(p)) != 0) {
      st = root_open(p) ? RC_E_CANCELLED : RC_OK; /* answer with what there is */
      break;
    }
    if (root_open(p) && p->cfg.deadline_ms > 0.0 &&
        elapsed_s(p, start_s) * 1000.0 >= p->cfg.deadline_ms) {
      /* An answer exists when the first plan was finished in time. */
      deadline_hit = 1;
      st = p->cfg.answer == RC_ANSWER_BEST_SEQUENCE && isfinite(p->best_total) ? RC_OK
                                                                                : RC_E_DEADLINE;
      break;
    }
    st = iterate(p);
    p->iterations_done = ++done;
  }
  phase_s[3] = rc_clock_now_s(NULL);
  if (st == RC_OK && !cancelled && !solved && !lossless) {
    st = improve_best(p, start_s);
    cancelled = cancel_requested(p); /* the local search stops on it too */
    /* a local search the deadline cut short is a decision the deadline bound */
    deadline_hit = deadline_hit || p->improve_stats.timed_out;
  }
  if (st == RC_OK) {
    st = extract_plan(p, out);
  }
  if (st == RC_OK && p->explain != NULL && !cancelled) { /* after the deadline, not on a stop */
    st = explain_root(p, out);
  }
  fill_stats(p, done, start_s, deadline_hit, &out->stats);
  out->stats.cancelled = cancelled;
  out->stats.first_plan_seconds = phase_s[1] - phase_s[0];
  out->stats.exact_seconds = phase_s[2] - phase_s[1];
  out->stats.tree_seconds = phase_s[3] - phase_s[2];
  out->stats.descent_seconds = p->improve_stats.descent_seconds;
  out->stats.restart_seconds = p->improve_stats.kick_seconds;
  return st;
}
