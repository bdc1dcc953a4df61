#include "reconf/monitor.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A log-normal reading's floor: it keeps the logarithm finite. */
#define LOG_FLOOR 1e-300

void rc_monitor_params_default(rc_monitor_params_t *params) {
  assert(params != NULL);
  *params = (rc_monitor_params_t){.move_scale = 0.5, .moves = 3};
}

/* How state dimension `dim` is read (its kind's table) and its noise s (the
 * unit's own key). */
static rc_reading_t dim_reading(const rc_system_t *sys, size_t dim, double *noise) {
  for (size_t u = 0; u < sys->units; u++) {
    const rc_kind_t *kind = rc_system_unit_kind(sys, u);
    const size_t first = sys->unit[u].state_dim;
    if (dim >= first && dim < first + kind->states) {
      const rc_kind_state_t *st = &kind->state[dim - first];
      *noise = st->reading == RC_READING_NONE
                   ? 0.0
                   : rc_kind_value(&sys->unit[u].model, st->noise_offset);
      return st->reading;
    }
  }
  *noise = 0.0;
  return RC_READING_NONE;
}

void rc_monitor_read(const rc_monitor_params_t *params, const rc_system_t *sys,
                     const rc_particles_t *truth, size_t i, rc_rng_t *rng,
                     double reading[RC_MAX_STATE_DIM]) {
  assert(params != NULL && sys != NULL && truth != NULL && rng != NULL && reading != NULL &&
         i < truth->count && truth->state_dim == sys->state_dim);
  (void)params;
  for (size_t d = 0; d < sys->state_dim; d++) {
    double s = 0.0;
    const double x = truth->state[d][i];
    switch (dim_reading(sys, d, &s)) {
    case RC_READING_NORMAL:
      reading[d] = rc_rng_normal(rng, x, s);
      break;
    case RC_READING_LOG_NORMAL:
      reading[d] = (x > LOG_FLOOR ? x : LOG_FLOOR) * exp(rc_rng_normal(rng, 0.0, s));
      break;
    case RC_READING_NONE:
      reading[d] = NAN; /* no sensor: no draw */
      break;
    }
  }
}

struct rc_filter {
  rc_monitor_params_t params;
  rc_powerchain_t *pc;
  size_t n;
  size_t state_dim;
  size_t param_dim;
  size_t configurations;
  rc_reading_model_t reading; /* how each state dimension is read */
  /* Per parameter dimension: its unit's prior (Eq. 21). */
  rc_normal_prior_t prior[RC_MAX_PARAM_DIM];
  size_t steps;
  size_t config[RC_MAX_STEPS];
  rc_demand_t demand[RC_MAX_STEPS];
  double readings[RC_MAX_STEPS][RC_MAX_STATE_DIM]; /* every step's, for re-simulations */
  double *loglik;   /* per particle: log-likelihood of all readings so far */
  double *recent;   /* per particle: the same since the last resampling (its weight) */
  double *proposal_loglik;
  size_t *picked;
  void *mem[3];
  rc_particles_t start;    /* initial states of every particle */
  rc_particles_t proposal; /* re-simulated proposals */
  rc_particles_t scratch;  /* resampling target */
  size_t resamplings, accepted, proposed;
};

void rc_monitor_reading_model(const rc_system_t *sys, rc_reading_model_t *model) {
  assert(sys != NULL && model != NULL && sys->state_dim <= RC_MAX_STATE_DIM);
  model->dims = sys->state_dim;
  for (size_t d = 0; d < sys->state_dim; d++) {
    model->kind[d] = dim_reading(sys, d, &model->noise[d]);
  }
}

int rc_monitor_reading_ok(const rc_reading_model_t *model, const double *reading) {
  assert(model != NULL && reading != NULL);
  for (size_t d = 0; d < model->dims; d++) {
    if (model->kind[d] != RC_READING_NONE &&
        (!isfinite(reading[d]) ||
         (model->kind[d] == RC_READING_LOG_NORMAL && !(reading[d] > 0.0)))) {
      return 0;
    }
  }
  return 1;
}

double rc_monitor_reading_loglik(const rc_reading_model_t *model, const rc_particles_t *set,
                                 size_t i, const double *reading) {
  assert(model != NULL && set != NULL && reading != NULL && i < set->count &&
         set->state_dim == model->dims);
  double ll = 0.0;
  for (size_t d = 0; d < model->dims; d++) {
    const double x = set->state[d][i];
    double z = 0.0;
    if (model->kind[d] == RC_READING_NORMAL) {
      z = (reading[d] - x) / model->noise[d];
    } else if (model->kind[d] == RC_READING_LOG_NORMAL) {
      z = (log(reading[d]) - log(x > LOG_FLOOR ? x : LOG_FLOOR)) / model->noise[d];
    }
    ll -= 0.5 * z * z;
  }
  return ll;
}

/* Log prior density of particle i's parameters (Eq. 21, up to a constant). */
static double prior_logpdf(const rc_filter_t *f, const rc_particles_t *set, size_t i) {
  double lp = 0.0;
  for (size_t d = 0; d < f->param_dim; d++) {
    const rc_normal_prior_t *of = &f->prior[d];
    if (!(of->sd > 0.0)) {
      continue; /* a fixed parameter: proposals keep it (zero spread) */
    }
    const double z = (set->param[d][i] - of->mean) / of->sd;
    lp -= 0.5 * z * z;
  }
  return lp;
}

/* Non-zero when `a` and `b` lay out particles alike: the same units with the
 * same kinds, state and parameter dimensions. */
static int same_layout(const rc_system_t *a, const rc_system_t *b) {
  if (a->units != b->units || a->state_dim != b->state_dim || a->param_dim != b->param_dim ||
      a->configurations != b->configurations) {
    return 0;
  }
  for (size_t u = 0; u < a->units; u++) {
    if (rc_system_unit_kind(a, u) != rc_system_unit_kind(b, u) ||
        a->unit[u].state_dim != b->unit[u].state_dim ||
        a->unit[u].param_dim != b->unit[u].param_dim) {
      return 0;
    }
  }
  return 1;
}

rc_filter_t *rc_filter_create(const rc_monitor_params_t *params, const rc_system_t *sys,
                              rc_powerchain_t *pc, size_t particles) {
  if (params == NULL || sys == NULL || pc == NULL || particles == 0 ||
      rc_powerchain_particle_count(pc) != particles ||
      !same_layout(sys, rc_powerchain_system(pc)) || sys->state_dim > RC_MAX_STATE_DIM ||
      sys->param_dim > RC_MAX_PARAM_DIM) {
    return NULL;
  }
  rc_filter_t *f = calloc(1, sizeof *f);
  if (f == NULL) {
    return NULL;
  }
  f->params = *params;
  f->pc = pc;
  f->n = particles;
  f->state_dim = sys->state_dim;
  f->param_dim = sys->param_dim;
  f->configurations = sys->configurations;
  rc_monitor_reading_model(sys, &f->reading);
  for (size_t u = 0; u < sys->units; u++) {
    for (size_t k = 0; k < rc_system_unit_kind(sys, u)->params; k++) {
      f->prior[sys->unit[u].param_dim + k] = rc_system_prior(sys, u, k);
    }
  }
  f->loglik = calloc(particles, sizeof(double));
  f->recent = calloc(particles, sizeof(double));
  f->proposal_loglik = calloc(particles, sizeof(double));
  f->picked = calloc(particles, sizeof(size_t));
  rc_particles_t *sets[3] = {&f->start, &f->proposal, &f->scratch};
  const size_t bytes = rc_particles_bytes(sys, particles);
  int ok = f->loglik && f->recent && f->proposal_loglik && f->picked;
  for (int k = 0; k < 3 && ok; k++) {
    f->mem[k] = malloc(bytes);
    ok = f->mem[k] && rc_particles_init(sets[k], sys, particles, f->mem[k], bytes) == RC_OK;
  }
  if (!ok) {
    rc_filter_destroy(f);
    return NULL;
  }
  return f;
}

void rc_filter_destroy(rc_filter_t *f) {
  if (f == NULL) {
    return;
  }
  free(f->loglik);
  free(f->recent);
  free(f->proposal_loglik);
  free(f->picked);
  for (int k = 0; k < 3; k++) {
    free(f->mem[k]);
  }
  free(f);
}

rc_status_t rc_filter_start(rc_filter_t *f, const rc_particles_t *set) {
  if (f == NULL || set == NULL || set->count != f->n) {
    return RC_E_INVALID_ARG;
  }
  if (set->state_dim != f->state_dim || set->param_dim != f->param_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  f->steps = 0;
  f->resamplings = f->accepted = f->proposed = 0;
  memset(f->loglik, 0, f->n * sizeof(double));
  memset(f->recent, 0, f->n * sizeof(double));
  return rc_particles_copy(&f->start, set);
}

/* Weights from the log-likelihoods, shifted by the largest so none
 * underflows. */
static void set_weights(rc_particles_t *set, const double *loglik) {
  double max_ll = -INFINITY;
  for (size_t i = 0; i < set->count; i++) {
    max_ll = loglik[i] > max_ll ? loglik[i] : max_ll;
  }
  double total = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    set->weight[i] = exp(loglik[i] - max_ll);
    total += set->weight[i];
  }
  for (size_t i = 0; i < set->count; i++) {
    set->weight[i] /= total;
  }
}

/* Re-simulate the proposal set from the start through every step so far,
 * accumulating each particle's log-likelihood. */
static rc_status_t simulate_proposals(rc_filter_t *f) {
  for (size_t d = 0; d < f->state_dim; d++) {
    memcpy(f->proposal.state[d], f->start.state[d], f->n * sizeof(double));
  }
  memset(f->proposal_loglik, 0, f->n * sizeof(double));
  for (size_t t = 0; t < f->steps; t++) {
    rc_status_t st = rc_powerchain_transition(f->pc, &f->proposal, &f->proposal, f->config[t],
                                              &f->demand[t]);
    if (st != RC_OK) {
      return st;
    }
    for (size_t i = 0; i < f->n; i++) {
      f->proposal_loglik[i] +=
          rc_monitor_reading_loglik(&f->reading, &f->proposal, i, f->readings[t]);
    }
  }
  return RC_OK;
}

/* One Metropolis-Hastings move of every particle's parameters: a Gaussian
 * random walk scaled to the posterior spread, accepted against prior times
 * the likelihood of all readings. */
static rc_status_t move(rc_filter_t *f, rc_particles_t *set, rc_rng_t *rng) {
  double sd[RC_MAX_PARAM_DIM];
  for (size_t d = 0; d < f->param_dim; d++) {
    double mean = 0.0, var = 0.0;
    for (size_t i = 0; i < f->n; i++) {
      mean += set->param[d][i];
    }
    mean /= (double)f->n;
    for (size_t i = 0; i < f->n; i++) {
      var += (set->param[d][i] - mean) * (set->param[d][i] - mean);
    }
    sd[d] = f->params.move_scale * sqrt(var / (double)f->n);
  }
  f->proposal.count = f->n;
  for (size_t i = 0; i < f->n; i++) {
    for (size_t d = 0; d < f->param_dim; d++) {
      f->proposal.param[d][i] = set->param[d][i] + rc_rng_normal(rng, 0.0, sd[d]);
    }
  }
  rc_particles_set_uniform_weights(&f->proposal);
  rc_status_t st = simulate_proposals(f);
  if (st != RC_OK) {
    return st;
  }
  for (size_t i = 0; i < f->n; i++) {
    int valid = 1;
    for (size_t d = 0; d < f->param_dim; d++) {
      valid = valid && f->proposal.param[d][i] >= 0.0;
    }
    f->proposed++;
    if (!valid) {
      continue; /* outside the prior's support */
    }
    const double log_ratio = prior_logpdf(f, &f->proposal, i) + f->proposal_loglik[i] -
                             prior_logpdf(f, set, i) - f->loglik[i];
    if (log(rc_rng_uniform(rng) + 1e-300) < log_ratio) {
      for (size_t d = 0; d < f->state_dim; d++) {
        set->state[d][i] = f->proposal.state[d][i];
      }
      for (size_t d = 0; d < f->param_dim; d++) {
        set->param[d][i] = f->proposal.param[d][i];
      }
      f->loglik[i] = f->proposal_loglik[i];
      f->accepted++;
    }
  }
  return RC_OK;
}

static rc_status_t resample_and_move(rc_filter_t *f, rc_particles_t *set, rc_rng_t *rng) {
  rc_status_t st = rc_particles_resample(&f->scratch, set, f->n, rng, f->picked);
  if (st != RC_OK) {
    return st;
  }
  for (size_t i = 0; i < f->n; i++) {
    f->proposal_loglik[i] = f->loglik[f->picked[i]];
  }
  memcpy(f->loglik, f->proposal_loglik, f->n * sizeof(double));
  memset(f->recent, 0, f->n * sizeof(double)); /* equal weights from here */
  st = rc_particles_copy(set, &f->scratch);
  for (unsigned k = 0; st == RC_OK && k < f->params.moves; k++) {
    st = move(f, set, rng);
  }
  f->resamplings++;
  rc_particles_set_uniform_weights(set);
  return st;
}

rc_status_t rc_filter_step(rc_filter_t *f, rc_particles_t *set, int config,
                           const rc_demand_t *demand, const double reading[RC_MAX_STATE_DIM],
                           rc_rng_t *rng) {
  if (f == NULL || set == NULL || demand == NULL || reading == NULL || rng == NULL ||
      set->count != f->n || config < 0 || (size_t)config >= f->configurations) {
    return RC_E_INVALID_ARG;
  }
  if (set->state_dim != f->state_dim || set->param_dim != f->param_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  if (!rc_monitor_reading_ok(&f->reading, reading)) {
    return RC_E_INVALID_ARG;
  }
  if (f->steps >= RC_MAX_STEPS) {
    return RC_E_CAPACITY;
  }
  rc_status_t st = rc_powerchain_transition(f->pc, set, set, (size_t)config, demand);
  if (st != RC_OK) {
    return st;
  }
  f->config[f->steps] = (size_t)config;
  f->demand[f->steps] = *demand;
  memcpy(f->readings[f->steps], reading, f->state_dim * sizeof(double));
  f->steps++;
  for (size_t i = 0; i < f->n; i++) {
    const double ll = rc_monitor_reading_loglik(&f->reading, set, i, reading);
    f->loglik[i] += ll;
    f->recent[i] += ll;
  }
  set_weights(set, f->recent);
  /* Resample and move every step: the estimate handed on is then equally
   * weighted (as the planner, the display and the daemon link assume), and
   * the moves keep it from collapsing. */
  return resample_and_move(f, set, rng);
}

void rc_filter_counts(const rc_filter_t *f, size_t *resamplings, size_t *accepted,
                      size_t *proposed) {
  *resamplings = f->resamplings;
  *accepted = f->accepted;
  *proposed = f->proposed;
}
