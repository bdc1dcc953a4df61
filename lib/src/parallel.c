#define _POSIX_C_SOURCE 200809L /* pthreads */
#include "reconf/parallel.h"

#include "planner_job.h"
#include "reconf/clock.h"
#include "reconf/model.h"

#include <assert.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* One search: its planner, workspaces, generator and answer. */
typedef struct {
  struct rc_parallel *par;
  rc_planner_t *planner;
  rc_model_t tree;
  rc_model_t rollout;
  int tree_open, rollout_open; /* rollout_open 0: rollouts use the tree's instance */
  rc_rng_t rng;
  rc_plan_t plan;
  rc_status_t status;
  unsigned long generation; /* the last job this search ran */
  pthread_t thread;
  int started;
} search_t;

struct rc_parallel {
  rc_planner_config_t cfg;
  rc_model_factory_t factory;
  unsigned threads;
  search_t search[RC_MAX_THREADS];
  /* The current job, read by every search while it runs. */
  const rc_particles_t *root;
  const rc_mission_t *mission;
  size_t step;
  int previous;
  double start_s; /* the job's start on the planners' clock */
  /* Workers wait for a new generation; the caller waits for pending == 0. */
  pthread_mutex_t lock;
  pthread_cond_t start;
  pthread_cond_t done;
  unsigned long generation;
  unsigned pending;
  int stopping;
  int sync_ready;
  int answered; /* the search whose plan the last rc_parallel_plan returned; -1: none */
};

/* Every search's deadline counts from the job's start, so a thread that
 * wakes late does not make the decision late. */
static void run_search(rc_parallel_t *par, search_t *s, rc_rng_t *rng) {
  s->status = rc_planner_plan_from(s->planner, par->root, par->mission, par->step,
                                   par->previous, rng, par->start_s, &s->plan);
}

static void *worker_main(void *arg) {
  search_t *s = arg;
  rc_parallel_t *par = s->par;
  pthread_mutex_lock(&par->lock);
  for (;;) {
    while (s->generation == par->generation && !par->stopping) {
      pthread_cond_wait(&par->start, &par->lock);
    }
    if (par->stopping) {
      break;
    }
    s->generation = par->generation;
    pthread_mutex_unlock(&par->lock);
    run_search(par, s, &s->rng);
    pthread_mutex_lock(&par->lock);
    if (--par->pending == 0) {
      pthread_cond_signal(&par->done);
    }
  }
  pthread_mutex_unlock(&par->lock);
  return NULL;
}

/* Thread k's share of the iteration budget. */
static uint64_t iterations_of(uint64_t total, unsigned threads, unsigned k) {
  return total / threads + (k < total % threads ? 1 : 0);
}

static rc_status_t open_search(rc_parallel_t *par, unsigned k, unsigned char *mem,
                               size_t share) {
  search_t *s = &par->search[k];
  s->par = par;
  rc_planner_config_t cfg = par->cfg;
  cfg.iterations = iterations_of(par->cfg.iterations, par->threads, k);
  if (par->cfg.iterations > 0 && cfg.iterations == 0) {
    cfg.iterations = 1; /* more threads than iterations: each still answers */
  }
  const rc_model_factory_t *f = &par->factory;
  s->tree_open = f->open(f->ctx, cfg.particles, 0, &s->tree);
  if (!s->tree_open) {
    return RC_E_NO_MEMORY;
  }
  if (cfg.rollout_particles != cfg.particles || f->rollout_differs) {
    s->rollout_open = f->open(f->ctx, cfg.rollout_particles, 1, &s->rollout);
    if (!s->rollout_open) {
      return RC_E_NO_MEMORY;
    }
  }
  rc_status_t st = RC_OK;
  s->planner = rc_planner_create(&cfg, &s->tree, s->rollout_open ? &s->rollout : &s->tree, mem,
                                 share, &st);
  return s->planner ? RC_OK : st;
}

static rc_status_t start_workers(rc_parallel_t *par) {
  if (pthread_mutex_init(&par->lock, NULL) != 0) {
    return RC_E_NO_MEMORY;
  }
  if (pthread_cond_init(&par->start, NULL) != 0) {
    pthread_mutex_destroy(&par->lock);
    return RC_E_NO_MEMORY;
  }
  if (pthread_cond_init(&par->done, NULL) != 0) {
    pthread_cond_destroy(&par->start);
    pthread_mutex_destroy(&par->lock);
    return RC_E_NO_MEMORY;
  }
  par->sync_ready = 1;
  for (unsigned k = 1; k < par->threads; k++) {
    search_t *s = &par->search[k];
    if (pthread_create(&s->thread, NULL, worker_main, s) != 0) {
      return RC_E_NO_MEMORY;
    }
    s->started = 1;
  }
  return RC_OK;
}

rc_parallel_t *rc_parallel_create_with(const rc_planner_config_t *cfg, unsigned threads,
                                       const rc_model_factory_t *factory, void *mem,
                                       size_t mem_size, rc_status_t *status) {
  rc_status_t st = RC_OK;
  rc_parallel_t *par = NULL;
  /* A share too small for a planner is found by rc_planner_create. */
  if (cfg == NULL || factory == NULL || factory->open == NULL || factory->close == NULL ||
      mem == NULL || threads < 1 || threads > RC_MAX_THREADS ||
      rc_planner_config_check(cfg, NULL) != RC_OK) {
    st = RC_E_INVALID_ARG;
  } else if ((par = calloc(1, sizeof *par)) == NULL) {
    st = RC_E_NO_MEMORY;
  }
  if (par != NULL) {
    par->cfg = *cfg;
    par->factory = *factory;
    par->threads = threads;
    const size_t share = (mem_size / threads) & ~(size_t)63; /* keep each share aligned */
    for (unsigned k = 0; k < threads && st == RC_OK; k++) {
      st = open_search(par, k, (unsigned char *)mem + k * share, share);
    }
    st = st == RC_OK ? start_workers(par) : st;
    if (st != RC_OK) {
      par->factory.release = NULL; /* on failure the caller keeps the factory */
      rc_parallel_destroy(par);
      par = NULL;
    }
  }
  if (status != NULL) {
    *status = st;
  }
  return par;
}

void rc_parallel_destroy(rc_parallel_t *par) {
  if (par == NULL) {
    return;
  }
  if (par->sync_ready) {
    pthread_mutex_lock(&par->lock);
    par->stopping = 1;
    pthread_cond_broadcast(&par->start);
    pthread_mutex_unlock(&par->lock);
  }
  for (unsigned k = 0; k < par->threads; k++) {
    search_t *s = &par->search[k];
    if (s->started) {
      pthread_join(s->thread, NULL);
    }
    if (s->rollout_open) {
      par->factory.close(par->factory.ctx, &s->rollout);
    }
    if (s->tree_open) {
      par->factory.close(par->factory.ctx, &s->tree);
    }
  }
  if (par->sync_ready) {
    pthread_cond_destroy(&par->done);
    pthread_cond_destroy(&par->start);
    pthread_mutex_destroy(&par->lock);
  }
  if (par->factory.release != NULL) {
    par->factory.release(par->factory.ctx);
  }
  free(par);
}

unsigned rc_parallel_threads(const rc_parallel_t *par) {
  assert(par != NULL);
  return par->threads;
}

/* What the searches minimise, for a replayed plan: the objective's loss
 * plus the change penalties along it. */
static double plan_loss(const rc_planner_config_t *cfg, const rc_plan_t *plan, int previous) {
  double loss = plan->predicted_loss;
  int last = previous;
  for (size_t k = 0; k < plan->steps; k++) {
    const int now = plan->plan[k];
    loss += now == last || last < 0 ? 0.0 : cfg->change_penalty;
    last = now;
  }
  return loss;
}

static void add_stats(rc_planner_stats_t *sum, const rc_planner_stats_t *s) {
  sum->iterations += s->iterations;
  sum->nodes += s->nodes;
  sum->node_capacity += s->node_capacity;
  sum->stored_sets += s->stored_sets;
  sum->set_capacity += s->set_capacity;
  sum->group_sets += s->group_sets;
  sum->group_capacity += s->group_capacity;
  sum->arena_bytes += s->arena_bytes;
  sum->arena_size += s->arena_size;
  sum->group_steps += s->group_steps;
  for (size_t g = 0; g < RC_MAX_GROUPS; g++) {
    sum->steps_of_group[g] += s->steps_of_group[g];
  }
  sum->reused_group_steps += s->reused_group_steps;
  sum->rollout_skipped_groups |= s->rollout_skipped_groups;
  sum->particle_steps += s->particle_steps;
  sum->exact_replays += s->exact_replays;
  sum->arena_full |= s->arena_full;
  sum->deadline_hit |= s->deadline_hit;
  sum->cancelled |= s->cancelled;
  sum->exact |= s->exact;
  sum->first_plan_lossless |= s->first_plan_lossless;
  sum->first_plan_seconds += s->first_plan_seconds; /* summed over the threads */
  sum->exact_seconds += s->exact_seconds;
  sum->tree_seconds += s->tree_seconds;
  sum->descent_seconds += s->descent_seconds;
  sum->restart_seconds += s->restart_seconds;
  sum->exact_complete |= s->exact_complete;
  sum->exact_nodes += s->exact_nodes;
  sum->exact_leaves += s->exact_leaves;
  sum->exact_pruned += s->exact_pruned;
}

/* The best plan of the searches that answered, into out. */
static rc_status_t merge(rc_parallel_t *par, rc_plan_t *out) {
  int best = -1;
  double best_loss = 0.0;
  rc_planner_stats_t sum;
  memset(&sum, 0, sizeof sum);
  for (unsigned k = 0; k < par->threads; k++) {
    const search_t *s = &par->search[k];
    if (s->status != RC_OK) {
      continue;
    }
    add_stats(&sum, &s->plan.stats);
    const double loss = plan_loss(&par->cfg, &s->plan, par->previous);
    if (best < 0 || loss < best_loss) {
      best = (int)k;
      best_loss = loss;
    }
  }
  if (best < 0) {
    return par->search[0].status;
  }
  par->answered = best;
  *out = par->search[best].plan;
  out->stats = sum;
  return RC_OK;
}

rc_status_t rc_parallel_plan(rc_parallel_t *par, const rc_particles_t *root,
                             const rc_mission_t *mission, size_t step, int previous,
                             rc_rng_t *rng, rc_plan_t *out) {
  if (par == NULL || root == NULL || mission == NULL || rng == NULL || out == NULL) {
    return RC_E_INVALID_ARG;
  }
  par->answered = -1;
  if (par->threads == 1) { /* exactly the single planner */
    rc_status_t st = rc_planner_plan(par->search[0].planner, root, mission, step, previous, rng,
                                     out);
    par->answered = st == RC_OK ? 0 : -1;
    return st;
  }
  const double start_s = rc_clock_now_s(par->cfg.clock);
  par->start_s = start_s;
  /* Seeds first, so the caller's generator is free for thread 0's search. */
  for (unsigned k = 1; k < par->threads; k++) {
    rc_rng_seed(&par->search[k].rng, rc_rng_next(rng));
  }
  pthread_mutex_lock(&par->lock);
  par->root = root;
  par->mission = mission;
  par->step = step;
  par->previous = previous;
  par->pending = par->threads - 1;
  par->generation++;
  pthread_cond_broadcast(&par->start);
  pthread_mutex_unlock(&par->lock);
  run_search(par, &par->search[0], rng);
  pthread_mutex_lock(&par->lock);
  while (par->pending > 0) {
    pthread_cond_wait(&par->done, &par->lock);
  }
  pthread_mutex_unlock(&par->lock);
  rc_status_t st = merge(par, out);
  if (st == RC_OK) {
    out->stats.seconds = rc_clock_now_s(par->cfg.clock) - start_s;
  }
  return st;
}

rc_status_t rc_parallel_set_history(rc_parallel_t *par, const rc_history_t *history) {
  if (par == NULL) {
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = RC_OK;
  for (unsigned k = 0; st == RC_OK && k < par->threads; k++) {
    st = rc_planner_set_history(par->search[k].planner, history);
  }
  return st;
}

size_t rc_parallel_root_alternatives(const rc_parallel_t *par, rc_alternative_t *out, size_t cap) {
  if (par == NULL || par->answered < 0) {
    return 0;
  }
  return rc_planner_root_alternatives(par->search[par->answered].planner, out, cap);
}
