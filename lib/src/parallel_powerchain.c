/* The root-parallel planner over a system's power chain (parallel.h,
 * rc_parallel_create): a model factory whose instances are power-chain
 * workspaces of one system, the rollouts' with their own integrator. The
 * parallel planner itself sees only the factory (model.h). */
#include "reconf/parallel.h"

#include <stdlib.h>

typedef struct {
  rc_system_t sys;
  rc_integrator_kind_t rollout_integrator;
  unsigned rk4_substeps;
} chain_factory_t;

static int open_chain(void *ctx, size_t particles, int rollout, rc_model_t *out) {
  const chain_factory_t *f = ctx;
  rc_powerchain_t *pc = rc_powerchain_create(&f->sys, particles);
  if (pc == NULL) {
    return 0;
  }
  if (rollout && rc_powerchain_set_integrator(pc, f->rollout_integrator, f->rk4_substeps) != RC_OK) {
    rc_powerchain_destroy(pc);
    return 0;
  }
  *out = rc_powerchain_model(pc);
  return 1;
}

static void close_chain(void *ctx, rc_model_t *model) {
  (void)ctx;
  rc_powerchain_destroy(model->self);
}

rc_parallel_t *rc_parallel_create(const rc_planner_config_t *cfg, unsigned threads,
                                  const rc_system_t *sys,
                                  rc_integrator_kind_t rollout_integrator, unsigned rk4_substeps,
                                  void *mem, size_t mem_size, rc_status_t *status) {
  chain_factory_t *ctx = sys != NULL ? malloc(sizeof *ctx) : NULL;
  if (ctx == NULL) {
    if (status != NULL) {
      *status = sys == NULL ? RC_E_INVALID_ARG : RC_E_NO_MEMORY;
    }
    return NULL;
  }
  *ctx = (chain_factory_t){*sys, rollout_integrator, rk4_substeps};
  const rc_model_factory_t factory = {
      .open = open_chain,
      .close = close_chain,
      .release = free,
      .ctx = ctx,
      .rollout_differs = rollout_integrator != RC_INTEGRATOR_CVODE,
  };
  rc_status_t st = RC_OK;
  rc_parallel_t *par = rc_parallel_create_with(cfg, threads, &factory, mem, mem_size, &st);
  if (par == NULL) {
    free(ctx); /* create_with released nothing it did not make */
  }
  if (status != NULL) {
    *status = st;
  }
  return par;
}
