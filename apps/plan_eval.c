/* The judge of plan quality: exact replays of whole sequences with a prefix
 * stack, and an admissible lower bound (docs/suite.md). */
#include "plan_eval.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Subsets of one group: at most 2^RC_MAX_GROUP_UNITS. */
#define SUBSETS (1u << RC_MAX_GROUP_UNITS)

struct plan_eval {
  const rc_system_t *sys;
  const rc_mission_t *mission;
  rc_powerchain_t *pc;
  size_t n, steps;
  uint16_t *allowed;     /* steps x configurations */
  size_t *allowed_count; /* per step */
  eval_set_t *stack;     /* stack[d]: states at the start of step d, d = 0..steps */
  double *cost;          /* cost[d]: summed risk of steps 0..d-1 of the prefix */
  int *prefix;           /* the configurations of the stack's prefix */
  size_t valid;          /* stack[0..valid] are those of prefix[0..valid-1] */
  double *capacity;      /* bound scratch: groups x SUBSETS x n */
  uint64_t *shortbits;   /* bound scratch: steps x groups x SUBSETS x words */
  size_t words;          /* 64-bit words of one bit per particle */
  double total_weight;
  int monotone;
  uint64_t transitions;
};

rc_status_t eval_set_alloc(const rc_system_t *sys, size_t n, eval_set_t *set) {
  const size_t bytes = rc_particles_bytes(sys, n);
  set->mem = malloc(bytes);
  if (set->mem == NULL) {
    return RC_E_NO_MEMORY;
  }
  rc_status_t st = rc_particles_init(&set->p, sys, n, set->mem, bytes);
  set->p.count = n;
  return st;
}

rc_status_t eval_set_new(const plan_eval_t *ev, eval_set_t *set) {
  return eval_set_alloc(ev->sys, ev->n, set);
}

void eval_set_free(eval_set_t *set) {
  free(set->mem);
  set->mem = NULL;
}

void plan_eval_destroy(plan_eval_t *ev) {
  if (ev == NULL) {
    return;
  }
  for (size_t d = 0; ev->stack && d <= ev->steps; d++) {
    eval_set_free(&ev->stack[d]);
  }
  rc_powerchain_destroy(ev->pc);
  free(ev->stack);
  free(ev->cost);
  free(ev->prefix);
  free(ev->allowed);
  free(ev->allowed_count);
  free(ev->capacity);
  free(ev->shortbits);
  free(ev);
}

plan_eval_t *plan_eval_create(const rc_system_t *sys, const rc_mission_t *mission,
                              const rc_particles_t *root) {
  plan_eval_t *ev = calloc(1, sizeof *ev);
  if (ev == NULL) {
    return NULL;
  }
  ev->sys = sys;
  ev->mission = mission;
  ev->n = root->count;
  ev->steps = mission->steps;
  ev->monotone = 1;
  ev->pc = rc_powerchain_create(sys, ev->n);
  ev->stack = calloc(ev->steps + 1, sizeof *ev->stack);
  ev->cost = calloc(ev->steps + 1, sizeof *ev->cost);
  ev->prefix = calloc(ev->steps + 1, sizeof *ev->prefix);
  ev->allowed = calloc(ev->steps * sys->configurations + 1, sizeof *ev->allowed);
  ev->allowed_count = calloc(ev->steps + 1, sizeof *ev->allowed_count);
  ev->words = (ev->n + 63) / 64;
  ev->capacity = calloc((size_t)sys->groups * SUBSETS * ev->n, sizeof *ev->capacity);
  ev->shortbits =
      calloc(ev->steps * sys->groups * SUBSETS * ev->words + 1, sizeof *ev->shortbits);
  if (!ev->pc || !ev->stack || !ev->cost || !ev->prefix || !ev->allowed || !ev->allowed_count ||
      !ev->capacity || !ev->shortbits) {
    plan_eval_destroy(ev);
    return NULL;
  }
  for (size_t d = 0; d <= ev->steps; d++) {
    if (eval_set_new(ev, &ev->stack[d]) != RC_OK) {
      plan_eval_destroy(ev);
      return NULL;
    }
  }
  if (rc_particles_copy(&ev->stack[0].p, root) != RC_OK) {
    plan_eval_destroy(ev);
    return NULL;
  }
  for (size_t t = 0; t < ev->steps; t++) {
    ev->allowed_count[t] =
        rc_system_allowed_list(sys, t, ev->allowed + t * sys->configurations);
  }
  return ev;
}

size_t plan_eval_steps(const plan_eval_t *ev) { return ev->steps; }

const rc_particles_t *plan_eval_root(const plan_eval_t *ev) { return &ev->stack[0].p; }

int plan_eval_monotone(const plan_eval_t *ev) { return ev->monotone; }

uint64_t plan_eval_transitions(const plan_eval_t *ev) { return ev->transitions; }

size_t plan_eval_allowed(const plan_eval_t *ev, size_t t, const uint16_t **list) {
  *list = ev->allowed + t * ev->sys->configurations;
  return ev->allowed_count[t];
}

static int is_allowed(const plan_eval_t *ev, size_t t, int c) {
  const uint16_t *list;
  const size_t count = plan_eval_allowed(ev, t, &list);
  if (c < 0) {
    return count == 0;
  }
  for (size_t k = 0; k < count; k++) {
    if (list[k] == (uint16_t)c) {
      return 1;
    }
  }
  return 0;
}

rc_status_t plan_eval_step(plan_eval_t *ev, const rc_particles_t *in, rc_particles_t *out, int c,
                           size_t t, double *risk) {
  if (t >= ev->steps || !is_allowed(ev, t, c)) {
    return RC_E_INVALID_ARG;
  }
  ev->transitions++;
  if (c < 0) { /* nothing may run: nothing degrades, every particle is short */
    *risk = 1.0;
    return in == out ? RC_OK : rc_particles_copy(out, in);
  }
  const rc_demand_t *demand = &ev->mission->demand[t];
  rc_status_t st = rc_powerchain_transition(ev->pc, in, out, (size_t)c, demand);
  if (st != RC_OK) {
    return st;
  }
  if (in != out) {
    for (size_t d = 0; d < in->state_dim; d++) {
      for (size_t i = 0; i < in->count; i++) {
        if (!(out->state[d][i] >= in->state[d][i])) {
          ev->monotone = 0;
        }
      }
    }
  }
  *risk = rc_powerchain_risk(ev->sys, out, (size_t)c, demand);
  return RC_OK;
}

rc_status_t plan_eval_prefix(plan_eval_t *ev, const int *seq, size_t depth, double *cost) {
  if (depth > ev->steps) {
    return RC_E_INVALID_ARG;
  }
  size_t d = 0;
  while (d < depth && d < ev->valid && ev->prefix[d] == seq[d]) {
    d++;
  }
  ev->valid = d;
  for (; d < depth; d++) {
    double risk;
    rc_status_t st = plan_eval_step(ev, &ev->stack[d].p, &ev->stack[d + 1].p, seq[d], d, &risk);
    if (st != RC_OK) {
      return st;
    }
    ev->prefix[d] = seq[d];
    ev->cost[d + 1] = ev->cost[d] + risk;
    ev->valid = d + 1;
  }
  *cost = ev->cost[depth];
  return RC_OK;
}

void plan_eval_survival(const plan_eval_t *ev, const int *seq, double *success, double *steps_met) {
  const rc_particles_t *root = &ev->stack[0].p;
  double alive = 0.0, met = 0.0, total = 0.0;
  for (size_t i = 0; i < ev->n; i++) {
    total += root->weight[i];
    size_t d = 0; /* steps met before particle i's first shortfall */
    while (d < ev->valid && seq[d] >= 0 &&
           !rc_powerchain_is_short(ev->sys, &ev->stack[d + 1].p, i, (size_t)seq[d],
                                   &ev->mission->demand[d])) {
      d++;
    }
    alive += d == ev->steps ? root->weight[i] : 0.0;
    met += (double)d * root->weight[i];
  }
  *success = total > 0.0 ? alive / total : 0.0;
  *steps_met = total > 0.0 ? met / total : 0.0;
}

rc_status_t plan_eval_sequence(plan_eval_t *ev, const int *seq, double cutoff, double *value,
                               int *complete) {
  size_t d = 0;
  while (d < ev->steps && d < ev->valid && ev->prefix[d] == seq[d]) {
    d++;
  }
  ev->valid = d;
  *complete = 1;
  for (; d < ev->steps; d++) {
    if (ev->cost[d] >= cutoff) {
      *complete = 0;
      break;
    }
    double cost;
    rc_status_t st = plan_eval_prefix(ev, seq, d + 1, &cost);
    if (st != RC_OK) {
      return st;
    }
  }
  *value = ev->cost[d];
  return RC_OK;
}

/* For every group subset and step, the particles of `set` that would be
 * short in that group if their states stayed as they are: one bit per
 * particle in ev->shortbits[((t * groups + g) * SUBSETS + s) * words]. */
static void fill_short_bits(plan_eval_t *ev, const rc_particles_t *set, size_t from) {
  const size_t groups = ev->sys->groups;
  for (size_t g = 0; g < groups; g++) {
    const unsigned subsets = 1u << ev->sys->group[g].units;
    for (unsigned s = 1; s < subsets; s++) {
      double *cap = ev->capacity + ((size_t)g * SUBSETS + s) * ev->n;
      for (size_t i = 0; i < set->count; i++) {
        cap[i] = rc_powerchain_group_capacity(ev->sys, set, i, g, s);
      }
      for (size_t t = from; t < ev->steps; t++) {
        const double need = rc_powerchain_group_demand(ev->sys, g, &ev->mission->demand[t]);
        uint64_t *bits = ev->shortbits + ((t * groups + g) * SUBSETS + s) * ev->words;
        memset(bits, 0, ev->words * sizeof *bits);
        for (size_t i = 0; i < set->count; i++) {
          if (cap[i] < need) {
            bits[i / 64] |= UINT64_C(1) << (i % 64);
          }
        }
      }
    }
  }
}

/* Risk of configuration c at step t if the states stayed those of the bits:
 * the same sum, in the same particle order, as rc_powerchain_risk. */
static double frozen_risk(const plan_eval_t *ev, const rc_particles_t *set, size_t c, size_t t) {
  const rc_configuration_t *cfg = &ev->sys->configuration[c];
  const size_t groups = ev->sys->groups;
  double short_weight = 0.0;
  for (size_t w = 0; w < ev->words; w++) {
    uint64_t word = 0;
    for (size_t g = 0; g < groups; g++) {
      word |= ev->shortbits[((t * groups + g) * SUBSETS + cfg->subset[g]) * ev->words + w];
    }
    while (word) {
      short_weight += set->weight[w * 64 + (size_t)__builtin_ctzll(word)];
      word &= word - 1;
    }
  }
  return ev->total_weight > 0.0 ? short_weight / ev->total_weight : 0.0;
}

double plan_eval_bound_set(plan_eval_t *ev, const rc_particles_t *set, size_t from) {
  ev->total_weight = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    ev->total_weight += set->weight[i];
  }
  fill_short_bits(ev, set, from);
  double bound = 0.0;
  for (size_t t = from; t < ev->steps; t++) {
    const uint16_t *list;
    const size_t count = plan_eval_allowed(ev, t, &list);
    double least = 1.0;
    for (size_t k = 0; k < count && least > 0.0; k++) {
      least = fmin(least, frozen_risk(ev, set, list[k], t));
    }
    bound += least;
  }
  return bound;
}

double plan_eval_bound(plan_eval_t *ev, size_t depth) {
  return plan_eval_bound_set(ev, &ev->stack[depth].p, depth);
}

void plan_eval_standard(const plan_eval_t *ev, int *plan) {
  for (size_t t = 0; t < ev->steps; t++) {
    plan[t] = ev->allowed_count[t] ? rc_system_fallback(ev->sys, t) : -1;
  }
}

rc_status_t plan_eval_greedy(plan_eval_t *ev, int *plan) {
  eval_set_t set = {0}, scratch = {0};
  rc_status_t st = eval_set_new(ev, &set);
  st = st ? st : eval_set_new(ev, &scratch);
  st = st ? st : rc_particles_copy(&set.p, plan_eval_root(ev));
  for (size_t t = 0; st == RC_OK && t < ev->steps; t++) {
    double risk;
    st = rc_greedy_choose(ev->pc, &set.p, &ev->mission->demand[t], t, &scratch.p, &plan[t],
                          &risk);
    st = st ? st : plan_eval_step(ev, &set.p, &set.p, plan[t], t, &risk);
  }
  eval_set_free(&set);
  eval_set_free(&scratch);
  return st;
}
