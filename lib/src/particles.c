#include "reconf/particles.h"

#include <assert.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RC_PARTICLE_ALIGN 64

static size_t array_bytes(size_t capacity) {
  size_t raw = capacity * sizeof(double);
  return (raw + RC_PARTICLE_ALIGN - 1) / RC_PARTICLE_ALIGN * RC_PARTICLE_ALIGN;
}

size_t rc_particles_bytes_dims(size_t state_dim, size_t param_dim, size_t capacity) {
  /* One extra alignment unit absorbs a misaligned caller buffer. */
  return (state_dim + param_dim + 1) * array_bytes(capacity) + RC_PARTICLE_ALIGN;
}

size_t rc_particles_bytes(const rc_system_t *sys, size_t capacity) {
  assert(sys != NULL);
  return rc_particles_bytes_dims(sys->state_dim, sys->param_dim, capacity);
}

rc_status_t rc_particles_init_dims(rc_particles_t *set, size_t state_dim, size_t param_dim,
                                   size_t capacity, void *mem, size_t mem_size) {
  if (set == NULL || mem == NULL || capacity == 0 || state_dim > RC_MAX_STATE_DIM ||
      param_dim > RC_MAX_PARAM_DIM ||
      capacity > SIZE_MAX / (4 * (RC_MAX_STATE_DIM + RC_MAX_PARAM_DIM + 1) * sizeof(double))) {
    return RC_E_INVALID_ARG;
  }
  if (mem_size < rc_particles_bytes_dims(state_dim, param_dim, capacity)) {
    return RC_E_NO_MEMORY;
  }
  uintptr_t base = (uintptr_t)mem;
  base = (base + RC_PARTICLE_ALIGN - 1) / RC_PARTICLE_ALIGN * RC_PARTICLE_ALIGN;
  char *p = (char *)mem + (base - (uintptr_t)mem);
  const size_t stride = array_bytes(capacity);
  memset(set, 0, sizeof *set);
  set->capacity = capacity;
  set->state_dim = state_dim;
  set->param_dim = param_dim;
  for (size_t d = 0; d < state_dim; d++, p += stride) {
    set->state[d] = (double *)(void *)p;
  }
  for (size_t d = 0; d < param_dim; d++, p += stride) {
    set->param[d] = (double *)(void *)p;
  }
  set->weight = (double *)(void *)p;
  return RC_OK;
}

rc_status_t rc_particles_init(rc_particles_t *set, const rc_system_t *sys, size_t capacity,
                              void *mem, size_t mem_size) {
  if (sys == NULL) {
    return RC_E_INVALID_ARG;
  }
  return rc_particles_init_dims(set, sys->state_dim, sys->param_dim, capacity, mem, mem_size);
}

rc_status_t rc_particles_copy(rc_particles_t *dst, const rc_particles_t *src) {
  if (dst == NULL || src == NULL) {
    return RC_E_INVALID_ARG;
  }
  if (src->count > dst->capacity) {
    return RC_E_CAPACITY;
  }
  if (src->state_dim != dst->state_dim || src->param_dim != dst->param_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  if (dst == src) {
    return RC_OK;
  }
  const size_t bytes = src->count * sizeof(double);
  for (size_t d = 0; d < src->state_dim; d++) {
    memcpy(dst->state[d], src->state[d], bytes);
  }
  for (size_t d = 0; d < src->param_dim; d++) {
    memcpy(dst->param[d], src->param[d], bytes);
  }
  memcpy(dst->weight, src->weight, bytes);
  dst->count = src->count;
  return RC_OK;
}

void rc_particles_set_uniform_weights(rc_particles_t *set) {
  assert(set != NULL);
  const double w = set->count ? 1.0 / (double)set->count : 0.0;
  for (size_t i = 0; i < set->count; i++) {
    set->weight[i] = w;
  }
}

rc_status_t rc_particles_resample(rc_particles_t *dst, const rc_particles_t *src, size_t count,
                                  rc_rng_t *rng, size_t *picked) {
  if (dst == NULL || src == NULL || rng == NULL || dst == src || src->count == 0 || count == 0 ||
      dst->state_dim != src->state_dim || dst->param_dim != src->param_dim) {
    return RC_E_INVALID_ARG;
  }
  if (count > dst->capacity) {
    return RC_E_CAPACITY;
  }
  double total = 0.0;
  for (size_t i = 0; i < src->count; i++) {
    total += src->weight[i];
  }
  if (!(total > 0.0)) {
    return RC_E_INVALID_ARG;
  }
  const double spacing = total / (double)count;
  double target = spacing * rc_rng_uniform(rng);
  double cumulative = src->weight[0];
  size_t i = 0;
  for (size_t k = 0; k < count; k++, target += spacing) {
    while (cumulative < target && i + 1 < src->count) {
      cumulative += src->weight[++i];
    }
    for (size_t d = 0; d < src->state_dim; d++) {
      dst->state[d][k] = src->state[d][i];
    }
    for (size_t d = 0; d < src->param_dim; d++) {
      dst->param[d][k] = src->param[d][i];
    }
    if (picked != NULL) {
      picked[k] = i;
    }
  }
  dst->count = count;
  rc_particles_set_uniform_weights(dst);
  return RC_OK;
}

static double draw_nonnegative(rc_rng_t *rng, const rc_normal_prior_t *prior) {
  double x = rc_rng_normal(rng, prior->mean, prior->sd);
  return x > 0.0 ? x : 0.0;
}

rc_status_t rc_particles_sample_prior(rc_particles_t *set, size_t count, const rc_system_t *sys,
                                      rc_rng_t *rng) {
  if (set == NULL || sys == NULL || rng == NULL || count == 0) {
    return RC_E_INVALID_ARG;
  }
  if (set->state_dim != sys->state_dim || set->param_dim != sys->param_dim) {
    return RC_E_SIZE_MISMATCH;
  }
  if (count > set->capacity) {
    return RC_E_CAPACITY;
  }
  set->count = count;
  /* Particle-major order: particle i's draws do not depend on the set size,
   * so a larger set extends a smaller one drawn with the same seed. */
  for (size_t i = 0; i < count; i++) {
    for (size_t u = 0; u < sys->units; u++) {
      for (size_t d = 0; d < rc_system_unit_kind(sys, u)->states; d++) {
        set->state[sys->unit[u].state_dim + d][i] = rc_system_initial_state(sys, u, d);
      }
    }
    for (size_t u = 0; u < sys->units; u++) {
      for (size_t k = 0; k < rc_system_unit_kind(sys, u)->params; k++) {
        const rc_normal_prior_t prior = rc_system_prior(sys, u, k);
        set->param[sys->unit[u].param_dim + k][i] = draw_nonnegative(rng, &prior);
      }
    }
  }
  rc_particles_set_uniform_weights(set);
  return RC_OK;
}

static int compare_doubles(const void *a, const void *b) {
  double x = *(const double *)a;
  double y = *(const double *)b;
  return (x > y) - (x < y);
}

double rc_particles_state_quantile(const rc_particles_t *set, size_t dim, double q,
                                   double *scratch) {
  assert(set != NULL && scratch != NULL && dim < set->state_dim);
  assert(q >= 0.0 && q <= 1.0);
  const size_t n = set->count;
  if (n == 0) {
    return NAN;
  }
  memcpy(scratch, set->state[dim], n * sizeof(double));
  qsort(scratch, n, sizeof(double), compare_doubles);
  const double h = q * (double)(n - 1);
  const size_t lo = (size_t)floor(h);
  const size_t hi = lo + 1 < n ? lo + 1 : lo;
  return scratch[lo] + (h - (double)lo) * (scratch[hi] - scratch[lo]);
}

/* Weighted mean of one array of the set. */
static double weighted_mean(const rc_particles_t *set, const double *x) {
  double sum = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    sum += set->weight[i] * x[i];
  }
  return sum;
}

double rc_particles_state_mean(const rc_particles_t *set, size_t dim) {
  assert(set != NULL && dim < set->state_dim);
  return weighted_mean(set, set->state[dim]);
}

double rc_particles_param_mean(const rc_particles_t *set, size_t dim) {
  assert(set != NULL && dim < set->param_dim);
  return weighted_mean(set, set->param[dim]);
}

rc_status_t rc_particles_check_values(const char *name, const char *label, const double *v,
                                      size_t n, char *why, size_t why_size) {
  if (v == NULL && n > 0) {
    snprintf(why, why ? why_size : 0, "%s (%s): missing", name, label);
    return RC_E_INVALID_ARG;
  }
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(v[i]) || v[i] < 0.0) {
      char value[40] = "";
      if (isfinite(v[i])) {
        snprintf(value, sizeof value, " = %g", v[i]);
      }
      snprintf(why, why ? why_size : 0, "%s[%zu] (%s)%s: %s", name, i, label, value,
               isfinite(v[i]) ? "must be >= 0" : "NaN or infinity");
      return RC_E_INVALID_ARG;
    }
  }
  return RC_OK;
}

rc_status_t rc_particles_check_rows(const rc_system_t *sys, int is_state, double *const *rows,
                                    size_t count, size_t n, char *why, size_t why_size) {
  char name[32], label[48];
  for (size_t d = 0; d < count; d++) {
    snprintf(name, sizeof name, "%s[%zu]", is_state ? "states" : "params", d);
    rc_status_t st = rc_particles_check_values(
        name, rc_system_dim_label(sys, is_state, d, label, sizeof label), rows[d], n, why,
        why_size);
    if (st != RC_OK) {
      return st;
    }
  }
  return RC_OK;
}
