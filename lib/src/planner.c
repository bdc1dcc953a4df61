/* MCTSUP: see planner.h and docs/planner.md. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */

#include "reconf/planner.h"

#include <assert.h>
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "reconf/arena.h"
#include "reconf/greedy.h"

#define NO_NODE (-1)
#define ROOT 0
#define ALIGN 64

/* One tree node: the configuration that led here from the parent, the
 * statistics of the search, and (when the arena had room) the particle
 * states reached. Parameters never change along the tree (Eq. 8), so they
 * are not stored per node. */
typedef struct {
  int32_t parent;
  int32_t child[RC_CONFIGURATIONS]; /* NO_NODE until expanded */
  int32_t slot;                     /* stored motor states, or NO_NODE: recompute on demand */
  uint64_t leak_key;                /* names the node's leak areas in the leak pool */
  uint32_t visits;
  uint8_t action;                   /* configuration index applied from the parent */
  uint8_t depth;                    /* steps applied since the root */
  uint8_t expanded;                 /* children created so far */
  double value_sum;                 /* sum of returns from this node on, its reward included */
  double best_return;               /* best of those returns */
  double reward;                    /* reward of the step into this node */
  double risk;                      /* step risk at this node, full particle set */
} node_t;

struct rc_planner {
  rc_planner_config_t cfg;
  rc_propulsion_t *tree;
  rc_propulsion_t *rollout;
  rc_particles_t work;      /* the state of node `work_node` */
  rc_particles_t scratch;   /* candidate evaluation for the plan's tail */
  rc_particles_t roll;      /* rollout particles */
  unsigned char *work_short; /* per particle: short on some step so far */
  unsigned char *scratch_short;
  unsigned char *roll_short;
  size_t *roll_picked;       /* source particle of each rollout particle */
  double roll_alpha_mean[2]; /* mean alpha of each motor over the rollout set */
  node_t *nodes;
  size_t node_cap;
  size_t node_count;
  /* Leak areas and motor states are kept apart. The leak areas after a
   * sequence of steps depend only on the engine sets applied, not on the
   * motors, so nodes with the same engine history share one entry of the
   * leak pool, found through an open-addressing table from leak_key to the
   * entry (table_cap a power of two). Motor eccentricities and the
   * "already short" flags are per node, in motor slots while they last. */
  unsigned char *leaks;  /* leak_cap entries of leak_bytes: l1 then l2 */
  uint64_t *leak_keys;
  size_t leak_bytes;
  size_t leak_cap;
  size_t leak_count;
  int32_t *leak_table;
  size_t table_cap;
  unsigned char *slots;  /* slot_cap motor slots of slot_bytes: e1, e2, flags */
  size_t slot_bytes;
  size_t slot_cap;
  size_t slot_count;
  int32_t work_node;
  /* Whether work's leak areas are work_node's. With lazy leaks a step whose
   * engines meet D_t even at A_L,max steps only the motors, and the leak ODE
   * runs later, down from the nearest known ancestor, only if a step needs it. */
  int work_leaks_valid;
  size_t arena_used;
  size_t arena_size;
  /* per-search context */
  const rc_particles_t *root;
  const rc_mission_t *mission;
  size_t step0;
  size_t horizon;
  rc_configuration_t previous;
  rc_rng_t *rng;
  double return_min;
  double return_max;
  /* The best whole sequence evaluated so far: every transition is
   * deterministic given the root particles, so it is a real plan. */
  double best_total;
  uint8_t best_actions[RC_MAX_STEPS];
  size_t best_tree_depth;
  uint8_t rollout_actions[RC_MAX_STEPS]; /* the last rollout's, by depth */
  uint64_t transitions;
  uint64_t particle_steps;
  uint64_t reused_engine_steps; /* tree steps that took stored leak areas (leak table) */
  uint64_t exact_replays;
  /* Rollouts may skip the leak ODE when it cannot matter: the policy runs both
   * engines and never looks at leaks, and both engines at A_L,max still cover
   * every remaining step's demand (P_max falls with A, so any leak does). */
  int rollout_skips_engines;
  /* skip_irrelevant_engines is on and every root leak area is at most
   * A_L,max, so every leak in the search is (running engines are held there):
   * the bound behind the engine shortcuts (motors-only shortfall checks,
   * lazy leaks, motors-only rollouts). */
  int engine_shortcuts;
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
      .objective = RC_OBJECTIVE_SUMMED_RISK,
      .change_penalty = 0.0,
      .max_stored_sets = SIZE_MAX,
      .answer = RC_ANSWER_BEST_SEQUENCE,
      .exact_margin = 0.05,
      .share_leak_areas = 1,
      .skip_irrelevant_engines = 1,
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
  } else if (cfg->objective > RC_OBJECTIVE_MISSION_SUCCESS) {
    problem = "unknown objective";
  }
  if (why != NULL) {
    *why = problem;
  }
  return problem ? RC_E_INVALID_ARG : RC_OK;
}

static const char *const rollout_names[RC_ROLLOUT_POLICIES] = {"uniform", "feasible", "standard",
                                                               "balanced"};

rc_status_t rc_rollout_policy_parse(const char *name, rc_rollout_policy_t *out) {
  if (name == NULL || out == NULL) {
    return RC_E_INVALID_ARG;
  }
  for (int i = 0; i < RC_ROLLOUT_POLICIES; i++) {
    if (strcmp(name, rollout_names[i]) == 0) {
      *out = (rc_rollout_policy_t)i;
      return RC_OK;
    }
  }
  return RC_E_NOT_FOUND;
}

const char *rc_rollout_policy_name(rc_rollout_policy_t policy) {
  return policy < RC_ROLLOUT_POLICIES ? rollout_names[policy] : "?";
}

/* --- Layout --- */

static size_t align_up(size_t x) { return (x + ALIGN - 1) / ALIGN * ALIGN; }

static size_t slot_bytes_for(size_t particles) {
  return align_up(2 * particles * sizeof(double) + particles);
}

static size_t leak_bytes_for(size_t particles) { return align_up(2 * particles * sizeof(double)); }

static size_t fixed_bytes(const rc_planner_config_t *cfg) {
  return align_up(sizeof(struct rc_planner)) + 2 * rc_particles_bytes(cfg->particles) +
         rc_particles_bytes(cfg->rollout_particles) + 2 * align_up(cfg->particles) +
         align_up(cfg->rollout_particles) + align_up(cfg->rollout_particles * sizeof(size_t)) +
         8 * ALIGN;
}

size_t rc_planner_min_bytes(const rc_planner_config_t *cfg) {
  if (rc_planner_config_check(cfg, NULL) != RC_OK) {
    return 0;
  }
  return fixed_bytes(cfg) + (1 + RC_CONFIGURATIONS) * sizeof(node_t);
}

static int carve_set(rc_arena_t *arena, rc_particles_t *set, size_t count) {
  size_t bytes = rc_particles_bytes(count);
  void *mem = rc_arena_alloc(arena, bytes, ALIGN);
  return mem != NULL && rc_particles_init(set, count, mem, bytes) == RC_OK;
}

/* Nodes first (as many as the iteration budget can create, at most half of
 * what is left), then half the rest for leak-pool entries (with their table),
 * then motor slots; neither pool needs more entries than there are nodes. */
static void carve_tree(rc_planner_t *p, rc_arena_t *arena) {
  size_t left = rc_arena_remaining(arena, ALIGN);
  size_t want = p->cfg.iterations ? (size_t)p->cfg.iterations + 1 : SIZE_MAX / sizeof(node_t);
  size_t fit = left / 2 / sizeof(node_t);
  size_t min_nodes = 1 + RC_CONFIGURATIONS;
  p->node_cap = want < fit ? want : fit;
  p->node_cap = p->node_cap < min_nodes ? min_nodes : p->node_cap;
  p->node_cap = p->node_cap > INT32_MAX ? INT32_MAX : p->node_cap;
  p->nodes = rc_arena_alloc(arena, p->node_cap * sizeof(node_t), ALIGN);
  assert(p->nodes != NULL); /* guaranteed by the min_bytes check */

  p->leak_bytes = leak_bytes_for(p->cfg.particles);
  const size_t per_leak = p->leak_bytes + sizeof(uint64_t) + 2 * sizeof(int32_t);
  size_t leaks = rc_arena_remaining(arena, ALIGN) / 2 / per_leak;
  p->leak_cap = leaks < p->node_cap ? leaks : p->node_cap;
  size_t cap = 1;
  while (cap < 2 * p->leak_cap) {
    cap <<= 1;
  }
  p->leak_table = p->leak_cap ? rc_arena_alloc(arena, cap * sizeof(int32_t), ALIGN) : NULL;
  p->leak_keys = p->leak_cap ? rc_arena_alloc(arena, p->leak_cap * sizeof(uint64_t), ALIGN) : NULL;
  p->leaks = p->leak_cap ? rc_arena_alloc(arena, p->leak_cap * p->leak_bytes, ALIGN) : NULL;
  if (p->leak_table == NULL || p->leak_keys == NULL || p->leaks == NULL) {
    p->leak_cap = 0;
  }
  p->table_cap = p->leak_cap ? cap : 0;

  p->slot_bytes = slot_bytes_for(p->cfg.particles);
  size_t slots = rc_arena_remaining(arena, ALIGN) / p->slot_bytes;
  p->slot_cap = slots < p->node_cap ? slots : p->node_cap;
  p->slot_cap = p->slot_cap < p->cfg.max_stored_sets ? p->slot_cap : p->cfg.max_stored_sets;
  p->slots = p->slot_cap ? rc_arena_alloc(arena, p->slot_cap * p->slot_bytes, ALIGN) : NULL;
}

rc_planner_t *rc_planner_create(const rc_planner_config_t *cfg, rc_propulsion_t *tree,
                                rc_propulsion_t *rollout, void *mem, size_t mem_size,
                                rc_status_t *status) {
  rc_status_t st = rc_planner_config_check(cfg, NULL);
  if (st == RC_OK && (tree == NULL || rollout == NULL || mem == NULL)) {
    st = RC_E_INVALID_ARG;
  }
  if (st == RC_OK && (rc_propulsion_particle_count(tree) != cfg->particles ||
                      rc_propulsion_particle_count(rollout) != cfg->rollout_particles)) {
    st = RC_E_SIZE_MISMATCH;
  }
  if (st == RC_OK && mem_size < rc_planner_min_bytes(cfg)) {
    st = RC_E_NO_MEMORY;
  }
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
  p->tree = tree;
  p->rollout = rollout;
  int ok = carve_set(&arena, &p->work, cfg->particles) &&
           carve_set(&arena, &p->scratch, cfg->particles) &&
           carve_set(&arena, &p->roll, cfg->rollout_particles);
  p->work_short = rc_arena_alloc(&arena, cfg->particles, ALIGN);
  p->scratch_short = rc_arena_alloc(&arena, cfg->particles, ALIGN);
  p->roll_short = rc_arena_alloc(&arena, cfg->rollout_particles, ALIGN);
  p->roll_picked = rc_arena_alloc(&arena, cfg->rollout_particles * sizeof(size_t), ALIGN);
  assert(ok && p->work_short && p->scratch_short && p->roll_short &&
         p->roll_picked); /* min_bytes ensures it */
  (void)ok;
  carve_tree(p, &arena);
  p->arena_used = arena.used;
  p->arena_size = mem_size;
  return p;
}

/* --- Time --- */

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* --- Steps and rewards --- */

/* What a step costs: the step risk (the paper), or the weight of particles
 * short for the first time (so that the losses sum to 1 - P(success)). */
typedef struct {
  double risk;
  double first_short;
} step_outcome_t;

static double objective_loss(const rc_planner_t *p, const step_outcome_t *o) {
  return p->cfg.objective == RC_OBJECTIVE_MISSION_SUCCESS ? o->first_short : o->risk;
}

/* Score `set` at the end of step t under configuration `action`: its risk,
 * and the particles short for the first time (marked in `ever_short`). */
static step_outcome_t score_step(const rc_planner_t *p, const rc_particles_t *set,
                                 unsigned char *ever_short, int action, size_t t) {
  const rc_configuration_t cfg = rc_configuration_at(action);
  const rc_demand_t *demand = &p->mission->demand[t];
  const rc_propulsion_params_t *params = rc_propulsion_params(p->tree);
  /* Exact shortcut: when the engines meet D_t even at A_L,max, only the
   * motors can be short, and P_max need not be evaluated per particle. */
  const int motors_only = p->engine_shortcuts &&
                          rc_propulsion_engines_always_meet(params, cfg.engines, demand);
  double short_w = 0.0, first_w = 0.0, total_w = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    total_w += set->weight[i];
    const int is_short = motors_only
                             ? rc_propulsion_motors_short(params, set, i, cfg.motors, demand)
                             : rc_propulsion_is_short(params, set, i, cfg, demand);
    if (is_short) {
      short_w += set->weight[i];
      first_w += ever_short[i] ? 0.0 : set->weight[i];
      ever_short[i] = 1;
    }
  }
  return (step_outcome_t){.risk = total_w > 0.0 ? short_w / total_w : 0.0,
                          .first_short = total_w > 0.0 ? first_w / total_w : 0.0};
}

/* Advance `set` one step in place under configuration `action` and score it. */
static rc_status_t step_set(rc_planner_t *p, rc_propulsion_t *prop, rc_particles_t *set,
                            unsigned char *ever_short, int action, size_t t,
                            step_outcome_t *out) {
  rc_status_t st =
      rc_propulsion_transition(prop, set, set, rc_configuration_at(action), &p->mission->demand[t]);
  if (st != RC_OK) {
    return st;
  }
  p->transitions++;
  p->particle_steps += set->count;
  *out = score_step(p, set, ever_short, action, t);
  return RC_OK;
}

static double change_cost(const rc_planner_t *p, int from, int to) {
  return from == to ? 0.0 : p->cfg.change_penalty;
}

static int previous_action(const rc_planner_t *p, const node_t *n) {
  return n->parent == NO_NODE ? rc_configuration_index(p->previous) : n->action;
}

/* --- States of nodes --- */

/* Leak keys: with sharing, a node's engine history, each step appending its
 * engine set (1..3) as a base-4 digit, unique up to KEYED_DEPTH steps; else
 * (or deeper) a key of the node's own. */
#define KEYED_DEPTH 31
#define OWN_KEY (1ULL << 63)

static uint64_t leak_key_for(const rc_planner_t *p, int32_t parent, int action, int32_t id) {
  const node_t *n = &p->nodes[parent];
  if (!p->cfg.share_leak_areas || n->depth + 1 > KEYED_DEPTH || (n->leak_key & OWN_KEY)) {
    return OWN_KEY | (uint64_t)id;
  }
  return n->leak_key * 4u + rc_configuration_at(action).engines;
}

static size_t table_start(const rc_planner_t *p, uint64_t key) {
  uint64_t h = key * 0x9E3779B97F4A7C15ULL; /* Fibonacci hashing */
  return (size_t)(h >> 32) & (p->table_cap - 1);
}

/* The leak-pool entry holding `key`, or -1. */
static int32_t leak_find(const rc_planner_t *p, uint64_t key) {
  if (p->table_cap == 0) {
    return -1;
  }
  for (size_t i = table_start(p, key), probes = 0; probes < p->table_cap;
       i = (i + 1) & (p->table_cap - 1), probes++) {
    int32_t e = p->leak_table[i];
    if (e < 0 || p->leak_keys[e] == key) {
      return e;
    }
  }
  return -1;
}

static double *leak_entry(const rc_planner_t *p, int32_t e) {
  return (double *)(void *)(p->leaks + (size_t)e * p->leak_bytes);
}

/* Keep p->work's leak areas under `key` while the pool has room. */
static void leak_store(rc_planner_t *p, uint64_t key) {
  if (p->leak_count >= p->leak_cap) {
    return;
  }
  for (size_t i = table_start(p, key), probes = 0; probes < p->table_cap;
       i = (i + 1) & (p->table_cap - 1), probes++) {
    if (p->leak_table[i] >= 0) {
      continue;
    }
    int32_t e = (int32_t)p->leak_count++;
    p->leak_table[i] = e;
    p->leak_keys[e] = key;
    double *dst = leak_entry(p, e);
    memcpy(dst, p->work.state[RC_L1], p->cfg.particles * sizeof(double));
    memcpy(dst + p->cfg.particles, p->work.state[RC_L2], p->cfg.particles * sizeof(double));
    return;
  }
}

static unsigned char *slot_at(const rc_planner_t *p, int32_t slot) {
  return p->slots + (size_t)slot * p->slot_bytes;
}

/* Keep p->work's motor states and flags in a motor slot while there is one. */
static void save_motors(rc_planner_t *p, node_t *n) {
  if (p->slot_count >= p->slot_cap) {
    n->slot = NO_NODE;
    return;
  }
  n->slot = (int32_t)p->slot_count++;
  unsigned char *dst = slot_at(p, n->slot);
  const size_t bytes = p->cfg.particles * sizeof(double);
  memcpy(dst, p->work.state[RC_E1], bytes);
  memcpy(dst + bytes, p->work.state[RC_E2], bytes);
  memcpy(dst + 2 * bytes, p->work_short, p->cfg.particles);
}

/* A node whose states can be loaded without stepping: the root, or one with
 * a motor slot whose leak areas are in the pool (with lazy leaks, any node
 * with a motor slot: missing leaks are integrated when a step needs them).
 * Returns its leak-pool entry, 0 for the root, -2 for a slot without leaks,
 * -1 if not loadable. */
static int32_t loadable_leaks(const rc_planner_t *p, int32_t node) {
  if (node == ROOT) {
    return 0;
  }
  if (p->nodes[node].slot == NO_NODE) {
    return -1;
  }
  int32_t e = leak_find(p, p->nodes[node].leak_key);
  return e >= 0 ? e : (p->engine_shortcuts ? -2 : -1);
}

/* Work's leak areas from leak-pool entry `e`, or the root's when e < 0. */
static void load_leaks(rc_planner_t *p, int32_t e) {
  const size_t bytes = p->cfg.particles * sizeof(double);
  const double *l1 = e < 0 ? p->root->state[RC_L1] : leak_entry(p, e);
  const double *l2 = e < 0 ? p->root->state[RC_L2] : leak_entry(p, e) + p->cfg.particles;
  memcpy(p->work.state[RC_L1], l1, bytes);
  memcpy(p->work.state[RC_L2], l2, bytes);
  p->work_leaks_valid = 1;
}

static void load_states(rc_planner_t *p, int32_t node, int32_t leak) {
  const size_t n = p->cfg.particles;
  const size_t bytes = n * sizeof(double);
  if (node == ROOT) {
    for (int d = 0; d < RC_STATE_DIM; d++) {
      memcpy(p->work.state[d], p->root->state[d], bytes);
    }
    memset(p->work_short, 0, n);
    p->work_leaks_valid = 1;
    return;
  }
  const unsigned char *src = slot_at(p, p->nodes[node].slot);
  memcpy(p->work.state[RC_E1], src, bytes);
  memcpy(p->work.state[RC_E2], src + bytes, bytes);
  memcpy(p->work_short, src + 2 * bytes, n);
  if (leak >= 0) {
    load_leaks(p, leak);
  } else {
    p->work_leaks_valid = 0;
  }
}

/* Make work's leak areas those of p->work_node without touching its motors:
 * from the nearest ancestor whose leaks are known, the leak ODE down the
 * path, each result kept in the pool. */
static rc_status_t complete_leaks(rc_planner_t *p) {
  if (p->work_leaks_valid) {
    return RC_OK;
  }
  int32_t chain[RC_MAX_STEPS + 1];
  size_t len = 0;
  int32_t at = p->work_node;
  int32_t e = -1;
  while (at != ROOT && (e = leak_find(p, p->nodes[at].leak_key)) < 0) {
    assert(len <= RC_MAX_STEPS);
    chain[len++] = at;
    at = p->nodes[at].parent;
  }
  load_leaks(p, at == ROOT ? -1 : e);
  while (len > 0) {
    const node_t *n = &p->nodes[chain[--len]];
    const size_t t = p->step0 + n->depth - 1;
    rc_status_t st = rc_propulsion_step_engines(p->tree, &p->work,
                                                rc_configuration_at(n->action).engines,
                                                &p->mission->demand[t]);
    if (st != RC_OK) {
      p->work_leaks_valid = 0;
      return st;
    }
    p->transitions++;
    leak_store(p, n->leak_key);
  }
  return RC_OK;
}

/* Step p->work (a parent's states) into the child named by `key` under
 * `action` at step t. When the child's leak areas are in the pool they are
 * copied (bit for bit what CVODE would give again) and only the motors are
 * stepped; otherwise the full transition runs and its leak areas are kept. */
static rc_status_t advance(rc_planner_t *p, uint64_t key, int action, size_t t,
                           step_outcome_t *o) {
  const rc_configuration_t cfg = rc_configuration_at(action);
  const rc_demand_t *demand = &p->mission->demand[t];
  const rc_propulsion_params_t *params = rc_propulsion_params(p->tree);
  int32_t e = leak_find(p, key);
  const int defer = e < 0 && p->engine_shortcuts &&
                    rc_propulsion_engines_always_meet(params, cfg.engines, demand);
  if (e >= 0 || defer) {
    if (e >= 0) {
      load_leaks(p, e);
      p->reused_engine_steps++;
    } else {
      p->work_leaks_valid = 0;
    }
    rc_propulsion_step_motors(params, &p->work, cfg.motors, demand);
    *o = score_step(p, &p->work, p->work_short, action, t);
    return RC_OK;
  }
  rc_status_t st = complete_leaks(p);
  st = st ? st : step_set(p, p->tree, &p->work, p->work_short, action, t, o);
  if (st == RC_OK) {
    leak_store(p, key);
    p->work_leaks_valid = 1;
  }
  return st;
}

/* Put the states of `node` into p->work: from the deepest loadable ancestor,
 * step down the path (transitions are deterministic given the root). */
static rc_status_t materialize(rc_planner_t *p, int32_t node) {
  if (p->work_node == node) {
    return RC_OK;
  }
  int32_t chain[RC_MAX_STEPS + 1];
  size_t len = 0;
  int32_t at = node;
  int32_t leak;
  while ((leak = loadable_leaks(p, at)) == -1) {
    assert(len < RC_MAX_STEPS);
    chain[len++] = at;
    at = p->nodes[at].parent;
  }
  load_states(p, at, leak);
  p->work_node = at;
  while (len > 0) {
    const node_t *n = &p->nodes[chain[--len]];
    step_outcome_t o;
    rc_status_t st = advance(p, n->leak_key, n->action, p->step0 + n->depth - 1, &o);
    if (st != RC_OK) {
      p->work_node = NO_NODE;
      return st;
    }
    p->work_node = chain[len];
  }
  return RC_OK;
}

/* --- Search --- */

static int32_t new_node(rc_planner_t *p, int32_t parent, int action, uint64_t leak_key) {
  assert(p->node_count < p->node_cap);
  int32_t id = (int32_t)p->node_count++;
  node_t *n = &p->nodes[id];
  memset(n, 0, sizeof *n);
  n->parent = parent;
  n->slot = NO_NODE;
  n->leak_key = leak_key;
  n->best_return = -INFINITY;
  n->action = (uint8_t)(action < 0 ? 0 : action);
  n->depth = parent == NO_NODE ? 0 : (uint8_t)(p->nodes[parent].depth + 1);
  for (int a = 0; a < RC_CONFIGURATIONS; a++) {
    n->child[a] = NO_NODE;
  }
  return id;
}

/* Pick an untried configuration uniformly, expand it, and leave the child's
 * states in p->work. */
static rc_status_t expand(rc_planner_t *p, int32_t node, int32_t *child_out) {
  rc_status_t st = materialize(p, node);
  if (st != RC_OK) {
    return st;
  }
  node_t *n = &p->nodes[node];
  uint32_t k = rc_rng_below(p->rng, (uint32_t)(RC_CONFIGURATIONS - n->expanded));
  int action = 0;
  for (int a = 0; a < RC_CONFIGURATIONS; a++) {
    if (n->child[a] == NO_NODE && k-- == 0) {
      action = a;
      break;
    }
  }
  step_outcome_t o;
  const uint64_t key = leak_key_for(p, node, action, (int32_t)p->node_count);
  st = advance(p, key, action, p->step0 + n->depth, &o);
  if (st != RC_OK) {
    p->work_node = NO_NODE;
    return st;
  }
  int32_t id = new_node(p, node, action, key);
  n->child[action] = id;
  n->expanded++;
  node_t *c = &p->nodes[id];
  c->risk = o.risk;
  c->reward = -objective_loss(p, &o) - change_cost(p, previous_action(p, n), action);
  save_motors(p, c);
  p->work_node = id;
  *child_out = id;
  return RC_OK;
}

/* Configurations whose commanded units meet step t for the set's mean state. */
static int feasible_for_mean(const rc_planner_t *p, const rc_particles_t *set, size_t t,
                             int feasible[RC_CONFIGURATIONS]) {
  const rc_propulsion_params_t *params = rc_propulsion_params(p->rollout);
  const rc_demand_t *demand = &p->mission->demand[t];
  double mean[RC_STATE_DIM];
  for (int d = 0; d < RC_STATE_DIM; d++) {
    mean[d] = rc_particles_state_mean(set, (rc_state_dim_t)d);
  }
  int count = 0;
  for (int a = 0; a < RC_CONFIGURATIONS; a++) {
    rc_configuration_t cfg = rc_configuration_at(a);
    double engine_kw = 0.0, motor_kw = 0.0;
    for (unsigned u = 0; u < 2; u++) {
      if (cfg.engines & (1u << u)) {
        engine_kw += rc_engine_max_power_kw(&params->engine, mean[RC_L1 + u]);
      }
      if ((cfg.motors & (1u << u)) && !rc_motor_failed(&params->motor, mean[RC_E1 + u])) {
        motor_kw += params->motor.rated_power_kw;
      }
    }
    if (engine_kw >= demand->engine_demand_kw && motor_kw >= demand->motor_power_kw) {
      feasible[count++] = a;
    }
  }
  return count;
}

/* Eq. 17 on the rollout set's mean state and mean alpha: the motor set that
 * meets step t and leaves the more eccentric motor least eccentric. Cheap
 * (no particle is propagated) and it spends the healthier motor first. */
static int balanced_action(const rc_planner_t *p, size_t t) {
  const rc_particles_t *set = &p->roll;
  const rc_motor_params_t *mp = &rc_propulsion_params(p->rollout)->motor;
  const double need_kw = p->mission->demand[t].motor_power_kw;
  const double *alpha = p->roll_alpha_mean;
  double e[2];
  for (int u = 0; u < 2; u++) {
    e[u] = rc_particles_state_mean(set, (rc_state_dim_t)(RC_E1 + u));
  }
  unsigned best_motors = RC_UNITS_BOTH;
  double best_worst = INFINITY;
  for (unsigned motors = RC_UNIT1; motors <= RC_UNITS_BOTH; motors++) {
    int on[2] = {(motors & RC_UNIT1) && !rc_motor_failed(mp, e[0]),
                 (motors & RC_UNIT2) && !rc_motor_failed(mp, e[1])};
    int running = on[0] + on[1];
    if (running == 0 || running * mp->rated_power_kw < need_kw) {
      continue;
    }
    double worst = 0.0;
    for (int u = 0; u < 2; u++) {
      double next = rc_motor_next_eccentricity(mp, e[u], alpha[u], on[u] ? need_kw / running : 0.0,
                                               on[u] ? 1.0 / running : 0.0);
      worst = next > worst ? next : worst;
    }
    if (worst < best_worst) {
      best_worst = worst;
      best_motors = motors;
    }
  }
  return rc_configuration_index((rc_configuration_t){.engines = RC_UNITS_BOTH, .motors = best_motors});
}

static int rollout_action(rc_planner_t *p, size_t t) {
  switch (p->cfg.rollout) {
  case RC_ROLLOUT_UNIFORM:
    return (int)rc_rng_below(p->rng, RC_CONFIGURATIONS);
  case RC_ROLLOUT_FEASIBLE: {
    int feasible[RC_CONFIGURATIONS];
    int count = feasible_for_mean(p, &p->roll, t, feasible);
    if (count > 0) {
      return feasible[rc_rng_below(p->rng, (uint32_t)count)];
    }
    break;
  }
  case RC_ROLLOUT_BALANCED:
    return balanced_action(p, t);
  case RC_ROLLOUT_POLICIES:
    break;
  case RC_ROLLOUT_STANDARD:
    break;
  }
  return rc_configuration_index(rc_configuration_standard());
}

/* Systematic resampling of p->work into the rollout set (equal weights). */
static void draw_rollout_particles(rc_planner_t *p) {
  const size_t r = p->cfg.rollout_particles;
  rc_particles_t *dst = &p->roll;
  rc_status_t st = rc_particles_resample(dst, &p->work, r, p->rng, p->roll_picked);
  assert(st == RC_OK); /* sizes fixed at create, weights validated on input */
  (void)st;
  for (size_t k = 0; k < r; k++) {
    p->roll_short[k] = p->work_short[p->roll_picked[k]];
  }
  /* Parameters do not change along a rollout (Eq. 8): average them once. */
  for (int u = 0; u < 2; u++) {
    double sum = 0.0;
    for (size_t k = 0; k < r; k++) {
      sum += dst->param[RC_ALPHA1 + u][k];
    }
    p->roll_alpha_mean[u] = sum / (double)r;
  }
}

/* One rollout step of `set` in place under `action` at step t: only the
 * motors when the rollouts skip the leak ODE, else the full transition on
 * workspace `prop`. */
static rc_status_t rollout_step(rc_planner_t *p, rc_propulsion_t *prop, rc_particles_t *set,
                                unsigned char *ever_short, int action, size_t t,
                                step_outcome_t *o) {
  if (!p->rollout_skips_engines) {
    return step_set(p, prop, set, ever_short, action, t, o);
  }
  rc_propulsion_step_motors(rc_propulsion_params(prop), set, rc_configuration_at(action).motors,
                            &p->mission->demand[t]);
  p->particle_steps += set->count;
  *o = score_step(p, set, ever_short, action, t);
  return RC_OK;
}

/* Return of the rollout policy from p->work (the state after `depth` steps,
 * `last` the configuration applied in the step before) to the mission end. */
static rc_status_t rollout(rc_planner_t *p, size_t depth, int last, double *ret) {
  *ret = 0.0;
  if (depth >= p->horizon) {
    return RC_OK;
  }
  if (!p->rollout_skips_engines) { /* the rollout integrates leaks: it needs them now */
    rc_status_t st = complete_leaks(p);
    if (st != RC_OK) {
      return st;
    }
  }
  draw_rollout_particles(p);
  for (size_t d = depth; d < p->horizon; d++) {
    const size_t t = p->step0 + d;
    int action = rollout_action(p, t);
    p->rollout_actions[d] = (uint8_t)action;
    step_outcome_t o;
    rc_status_t st = rollout_step(p, p->rollout, &p->roll, p->roll_short, action, t, &o);
    if (st != RC_OK) {
      return st;
    }
    *ret += -objective_loss(p, &o) - change_cost(p, last, action);
    last = action;
  }
  return RC_OK;
}

/* The return of the last rollout's configurations (p->rollout_actions from
 * `depth` on) on every particle of p->work, which is left as it is: the
 * exact value of a sequence whose rollout ran on a subsample. */
static rc_status_t exact_rollout_return(rc_planner_t *p, size_t depth, int last, double *ret) {
  *ret = 0.0;
  rc_status_t st = p->rollout_skips_engines ? RC_OK : complete_leaks(p);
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
    st = rollout_step(p, p->tree, &p->scratch, p->scratch_short, action, t, &o);
    if (st != RC_OK) {
      return st;
    }
    *ret += -objective_loss(p, &o) - change_cost(p, last, action);
    last = action;
  }
  return RC_OK;
}

/* UCT with the exploration constant scaled to the range of returns seen. */
static int32_t select_child(const rc_planner_t *p, const node_t *n) {
  double range = p->return_max - p->return_min;
  double c = p->cfg.exploration * (range > 1e-9 ? range : 1e-9);
  double log_n = log((double)n->visits);
  double best = -INFINITY;
  int32_t best_id = NO_NODE;
  for (int a = 0; a < RC_CONFIGURATIONS; a++) {
    int32_t id = n->child[a];
    if (id == NO_NODE) {
      continue;
    }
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

/* Keep the iteration's whole sequence (the tree path, then the rollout
 * from its leaf) if its exact return `total` is the best so far. */
static void record_sequence(rc_planner_t *p, const int32_t *path, size_t len, double total) {
  if (!(total > p->best_total)) {
    return;
  }
  p->best_total = total;
  p->best_tree_depth = len - 1;
  for (size_t k = 1; k < len; k++) {
    p->best_actions[k - 1] = p->nodes[path[k]].action;
  }
  for (size_t d = len - 1; d < p->horizon; d++) {
    p->best_actions[d] = p->rollout_actions[d];
  }
}

/* One iteration: select, expand, roll out, back up. */
static rc_status_t iterate(rc_planner_t *p) {
  int32_t path[RC_MAX_STEPS + 2];
  size_t len = 0;
  int32_t node = ROOT;
  path[len++] = node;
  while (p->nodes[node].depth < p->horizon && p->nodes[node].expanded == RC_CONFIGURATIONS) {
    node = select_child(p, &p->nodes[node]);
    path[len++] = node;
  }
  double ret = 0.0;
  rc_status_t st = RC_OK;
  if (p->nodes[node].depth < p->horizon) {
    if (p->node_count < p->node_cap) {
      int32_t child;
      st = expand(p, node, &child);
      if (st == RC_OK) {
        path[len++] = child;
        node = child;
      }
    } else {
      st = materialize(p, node); /* arena full: evaluate the leaf by rollout only */
    }
    if (st == RC_OK) {
      st = rollout(p, p->nodes[node].depth, previous_action(p, &p->nodes[node]), &ret);
      ret = st == RC_OK ? ret : 0.0;
    }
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
    const node_t *leaf = &p->nodes[path[len - 1]];
    st = exact_rollout_return(p, leaf->depth, previous_action(p, leaf), &ret);
    if (st != RC_OK) {
      return st;
    }
    exact = 1;
  }
  if (exact) {
    record_sequence(p, path, len, tree_reward + ret);
  }
  backpropagate(p, path, len, ret);
  return RC_OK;
}

/* --- The plan --- */

static int32_t most_visited_child(const rc_planner_t *p, const node_t *n) {
  int32_t best = NO_NODE;
  for (int a = 0; a < RC_CONFIGURATIONS; a++) {
    int32_t id = n->child[a];
    if (id == NO_NODE) {
      continue;
    }
    const node_t *c = &p->nodes[id];
    const node_t *b = best == NO_NODE ? NULL : &p->nodes[best];
    if (b == NULL || c->visits > b->visits ||
        (c->visits == b->visits && c->value_sum / c->visits > b->value_sum / b->visits)) {
      best = id;
    }
  }
  return best;
}

/* The most visited path through the tree, then the greedy policy from the
 * last node to the mission's end, all on the full particle set. */
static rc_status_t extract_plan(rc_planner_t *p, rc_plan_t *out) {
  if (p->cfg.answer == RC_ANSWER_BEST_SEQUENCE) {
    for (size_t d = 0; d < p->horizon; d++) {
      out->plan[d] = rc_configuration_at(p->best_actions[d]);
    }
    out->tree_depth = p->best_tree_depth;
    out->search_return = p->best_total;
  } else {
    int32_t node = ROOT;
    size_t k = 0;
    for (int32_t next; (next = most_visited_child(p, &p->nodes[node])) != NO_NODE; node = next) {
      out->plan[k] = rc_configuration_at(p->nodes[next].action);
      k++;
    }
    out->tree_depth = k;
    const node_t *first = &p->nodes[p->nodes[ROOT].child[rc_configuration_index(out->plan[0])]];
    out->search_return = first->value_sum / first->visits;
  }
  rc_status_t st = materialize(p, ROOT);
  /* Replay the whole plan from the root so risk and success are consistent. */
  double success_loss = 0.0;
  for (size_t d = 0; st == RC_OK && d < p->horizon; d++) {
    const rc_demand_t *demand = &p->mission->demand[p->step0 + d];
    if (p->cfg.answer == RC_ANSWER_MOST_VISITED && d >= out->tree_depth) {
      st = rc_greedy_choose(p->tree, &p->work, demand, &p->scratch, &out->plan[d], NULL);
    }
    step_outcome_t o = {0.0, 0.0};
    if (st == RC_OK) {
      st = step_set(p, p->tree, &p->work, p->work_short, rc_configuration_index(out->plan[d]),
                    p->step0 + d, &o);
    }
    out->predicted_risk[d] = o.risk;
    out->predicted_summed_risk += o.risk;
    success_loss += o.first_short;
  }
  p->work_node = NO_NODE;
  out->predicted_success = 1.0 - success_loss;
  out->chosen = out->plan[0];
  return st;
}

static int budget_left(const rc_planner_t *p, uint64_t done, double start_s, int *deadline_hit) {
  if (p->cfg.iterations && done >= p->cfg.iterations) {
    return 0;
  }
  if (p->cfg.deadline_ms > 0.0 && (now_s() - start_s) * 1000.0 >= p->cfg.deadline_ms) {
    *deadline_hit = 1;
    return 0;
  }
  return 1;
}

static int leaks_at_most_max(const rc_particles_t *root, double max_leak_m2) {
  for (size_t i = 0; i < root->count; i++) {
    if (!(root->state[RC_L1][i] <= max_leak_m2 && root->state[RC_L2][i] <= max_leak_m2)) {
      return 0;
    }
  }
  return 1;
}

static int rollout_may_skip_engines(const rc_planner_t *p) {
  if (!p->engine_shortcuts ||
      (p->cfg.rollout != RC_ROLLOUT_BALANCED && p->cfg.rollout != RC_ROLLOUT_STANDARD)) {
    return 0;
  }
  const rc_propulsion_params_t *params = rc_propulsion_params(p->rollout);
  for (size_t t = p->step0; t < p->mission->steps; t++) {
    if (!rc_propulsion_engines_always_meet(params, RC_UNITS_BOTH, &p->mission->demand[t])) {
      return 0;
    }
  }
  return 1;
}

static void reset_search(rc_planner_t *p, const rc_particles_t *root, const rc_mission_t *mission,
                         size_t step, rc_configuration_t previous, rc_rng_t *rng) {
  p->root = root;
  p->mission = mission;
  p->step0 = step;
  p->horizon = mission->steps - step;
  p->previous = previous;
  p->rng = rng;
  p->node_count = 0;
  p->slot_count = 0;
  p->return_min = INFINITY;
  p->return_max = -INFINITY;
  p->best_total = -INFINITY;
  p->best_tree_depth = 0;
  p->transitions = 0;
  p->particle_steps = 0;
  p->reused_engine_steps = 0;
  p->exact_replays = 0;
  p->leak_count = 0;
  for (size_t i = 0; i < p->table_cap; i++) {
    p->leak_table[i] = -1;
  }
  p->engine_shortcuts =
      p->cfg.skip_irrelevant_engines &&
      leaks_at_most_max(root, rc_propulsion_params(p->tree)->engine.max_leak_area_m2);
  p->rollout_skips_engines = rollout_may_skip_engines(p);
  rc_status_t st = rc_particles_copy(&p->work, root); /* parameters once per search */
  assert(st == RC_OK);
  (void)st;
  memset(p->work_short, 0, p->cfg.particles);
  p->work_node = NO_NODE;
  p->work_leaks_valid = 0;
  new_node(p, NO_NODE, -1, 0);
}

rc_status_t rc_planner_plan(rc_planner_t *p, const rc_particles_t *root,
                            const rc_mission_t *mission, size_t step,
                            rc_configuration_t previous, rc_rng_t *rng, rc_plan_t *out) {
  if (p == NULL || root == NULL || mission == NULL || rng == NULL || out == NULL ||
      step >= mission->steps || mission->steps > RC_MAX_STEPS ||
      rc_configuration_index(previous) < 0) {
    return RC_E_INVALID_ARG;
  }
  if (root->count != p->cfg.particles) {
    return RC_E_SIZE_MISMATCH;
  }
  const double start_s = now_s();
  memset(out, 0, sizeof *out);
  reset_search(p, root, mission, step, previous, rng);
  out->steps = p->horizon;
  uint64_t done = 0;
  int deadline_hit = 0;
  rc_status_t st = RC_OK;
  /* The root's children come first whatever the budget: they are the answer. */
  while (st == RC_OK && (p->nodes[ROOT].expanded < RC_CONFIGURATIONS ||
                         budget_left(p, done, start_s, &deadline_hit))) {
    if (p->nodes[ROOT].expanded < RC_CONFIGURATIONS && p->cfg.deadline_ms > 0.0 &&
        (now_s() - start_s) * 1000.0 >= p->cfg.deadline_ms) {
      deadline_hit = 1;
      st = RC_E_DEADLINE;
      break;
    }
    st = iterate(p);
    done++;
  }
  if (st == RC_OK) {
    st = extract_plan(p, out);
  }
  out->stats = (rc_planner_stats_t){
      .iterations = done,
      .nodes = p->node_count,
      .node_capacity = p->node_cap,
      .stored_sets = p->slot_count,
      .set_capacity = p->slot_cap,
      .leak_sets = p->leak_count,
      .leak_capacity = p->leak_cap,
      .arena_bytes = p->arena_used,
      .arena_size = p->arena_size,
      .transitions = p->transitions,
      .reused_engine_steps = p->reused_engine_steps,
      .exact_replays = p->exact_replays,
      .rollouts_skipped_engines = p->rollout_skips_engines,
      .particle_steps = p->particle_steps,
      .seconds = now_s() - start_s,
      .arena_full = p->node_count >= p->node_cap,
      .deadline_hit = deadline_hit,
  };
  return st;
}
