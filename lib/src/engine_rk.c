/* The leak ODE by an embedded explicit Runge-Kutta pair with per-entry error
 * control and step sizes (engine_rk.h; the method, its constants and its
 * measurements: docs/performance.md, "Integrators for the leak ODE"). */
#include "engine_rk.h"

#include <assert.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define MAX_STAGES 7

/* An embedded pair with the first-same-as-last property: the last stage is
 * evaluated at the new solution (its row of `a` is the weights b), so an
 * accepted step's last rate is the next step's first. `e` = b - b_hat, the
 * weights of the error estimate. */
typedef struct {
  unsigned stages;
  double a[MAX_STAGES][MAX_STAGES - 1];
  double e[MAX_STAGES];
} rk_pair_t;

/* Dormand and Prince's 5(4) pair (J. Comput. Appl. Math. 6, 1980): the
 * fifth-order solution is propagated, the fourth-order one only estimates
 * the error. */
static const rk_pair_t dormand_prince = {
    .stages = 7,
    .a = {{0.0},
          {1.0 / 5.0},
          {3.0 / 40.0, 9.0 / 40.0},
          {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0},
          {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0},
          {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0},
          {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0}},
    .e = {71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0,
          -1.0 / 40.0},
};

/* Step-size rule h_new = h min(GROW, max(SHRINK, SAFETY r^(-1/4))) with
 * r = |err| / (abs_tol + rel_tol max(|A|, |A_new|)); a rejected step
 * (r > 1) never grows. */
#define SAFETY 0.9
#define SHRINK 0.2
#define GROW 5.0
/* A step that lands on the kink ends it once the entry is within LANDED
 * times its error tolerance below it; else the next step lands again. */
#define LANDED 100.0
/* An entry still active after this many rounds fails the call (CVODE's own
 * limit is 20000 steps; the leak ODE takes tens). */
#define MAX_ROUNDS 5000

struct leak_rk {
  size_t length;
  const rk_pair_t *pair;
  /* Active entries, packed in block order; block b's are
   * [block_end[b - 1], block_end[b]). */
  double *a, *t, *h, *kink, *slope, *y, *sum;
  double *k[MAX_STAGES];
  double *c_p, *c_n, *share_kw, *speed_rpm, *vibration;
  size_t *entry;  /* the entry (index into the caller's arrays) of packed j */
  size_t *moved;  /* every entry packed this call, in packing order */
  double *result; /* by entry: its integrated leak once it finished */
  double *landing; /* 1: this step is shortened to end on the kink, else 0 */
  size_t block_end[RC_ENGINE_MAX_BLOCKS];
  size_t blocks;
};

/* The arrays of one length, in the order create lays them out of its one
 * block (which is rk->a's: destroy frees that). */
#define RK_DOUBLE_ARRAYS (14 + MAX_STAGES)
_Static_assert(_Alignof(size_t) <= _Alignof(double), "size_t arrays follow the doubles");

leak_rk_t *leak_rk_create(size_t length, rc_leak_integrator_t method) {
  const size_t per_entry = RK_DOUBLE_ARRAYS * sizeof(double) + 2 * sizeof(size_t);
  if (length == 0 || length > SIZE_MAX / per_entry || method != RC_LEAK_INTEGRATOR_DP54) {
    return NULL;
  }
  leak_rk_t *rk = calloc(1, sizeof *rk);
  double *block = malloc(length * per_entry);
  if (rk == NULL || block == NULL) {
    free(rk);
    free(block);
    return NULL;
  }
  rk->length = length;
  rk->pair = &dormand_prince;
  double **arrays[RK_DOUBLE_ARRAYS] = {&rk->a,        &rk->t,       &rk->h,         &rk->kink,
                                       &rk->slope,    &rk->y,       &rk->sum,       &rk->c_p,
                                       &rk->c_n,      &rk->share_kw, &rk->speed_rpm, &rk->vibration,
                                       &rk->result,   &rk->landing};
  for (size_t s = 0; s < MAX_STAGES; s++) {
    arrays[14 + s] = &rk->k[s];
  }
  for (size_t i = 0; i < RK_DOUBLE_ARRAYS; i++) {
    *arrays[i] = block + i * length;
  }
  /* size_t after the doubles: their alignment divides a double's here */
  rk->entry = (size_t *)(void *)(block + RK_DOUBLE_ARRAYS * length);
  rk->moved = rk->entry + length;
  return rk;
}

void leak_rk_destroy(leak_rk_t *rk) {
  if (rk == NULL) {
    return;
  }
  free(rk->a); /* the one block of every array */
  free(rk);
}

/* rate = F(at) for every active entry, block by block. */
static void evaluate(leak_rk_t *rk, const leak_kernel_t *kernel, const double *at,
                     double *rate) {
  size_t j = 0;
  for (size_t b = 0; b < rk->blocks; b++) {
    const size_t end = rk->block_end[b];
    kernel_free_rates(&kernel[b], end - j, at + j, rk->share_kw + j, rk->c_p + j, rk->c_n + j,
                      rk->speed_rpm + j, rk->vibration + j, rate + j);
    j = end;
  }
}

/* Step 1: the moving entries in block order, each at t = 0 with its rate
 * and first step; returns their number. */
static size_t pack(leak_rk_t *rk, const leak_kernel_t *kernel, size_t blocks,
                   size_t block_length, const double *leak_m2, const double *c_p,
                   const double *c_n, const double *share_kw, const unsigned char *running) {
  size_t j = 0;
  for (size_t b = 0; b < blocks; b++) {
    const double cap = kernel[b].p->max_leak_area_m2;
    for (size_t k = b * block_length, end = k + block_length; k < end; k++) {
      if (running[k] && leak_m2[k] < cap) {
        rk->entry[j] = rk->moved[j] = k;
        rk->a[j] = leak_m2[k];
        rk->c_p[j] = c_p[k];
        rk->c_n[j] = c_n[k];
        rk->share_kw[j] = share_kw[k];
        rk->t[j] = 0.0;
        j++;
      }
    }
    rk->block_end[b] = j;
  }
  rk->blocks = blocks;
  return j;
}

/* The step from `a` (rate `rate`, rate slope dF/dA `slope`) that ends on
 * the kink at `kink`, or +inf when there is no kink ahead: the root of the
 * quadratic model D = h F + h^2 F F' / 2 of the distance D to the kink,
 * in the form 2 D / (F + sqrt(F^2 + 2 F F' D)) that has no cancellation;
 * +inf where the model never gets there. */
static inline double landing_step(double a, double rate, double slope, double kink) {
  const double distance = kink - a;
  const double disc = rate * rate + 2.0 * rate * slope * distance;
  /* Computed whatever the case, then chosen by selects of doubles: GCC
   * vectorises those, and not an int mask of the three tests. */
  const double root = 2.0 * distance / (rate + sqrt(disc > 0.0 ? disc : 0.0));
  double step = disc > 0.0 ? root : INFINITY;
  step = rate > 0.0 ? step : INFINITY;
  return distance > 0.0 ? step : INFINITY;
}

/* The first step of every entry: the whole duration, cut to land on its
 * saturation kink (with no slope known yet, the landing is Euler's). Within
 * a mission step most leaks move little enough that one step of the whole
 * duration passes the error test; an entry whose first step fails is
 * rejected once, and the step-size rule sizes its next from the estimate.
 * One block's n entries; restrict parameters, so that GCC vectorises it. */
static void first_steps_block(const leak_kernel_t *kernel, size_t n, double duration_s,
                              const double *restrict a, const double *restrict rate,
                              const double *restrict share_kw, double *restrict kink,
                              double *restrict slope, double *restrict landing,
                              double *restrict h) {
  for (size_t j = 0; j < n; j++) {
    const double saturation = kernel_saturation_leak(kernel, share_kw[j]);
    const double ahead = saturation > a[j] ? saturation : INFINITY;
    kink[j] = ahead;
    slope[j] = 0.0;
    const double land = landing_step(a[j], rate[j], 0.0, ahead);
    landing[j] = land < duration_s ? 1.0 : 0.0;
    h[j] = land < duration_s ? land : duration_s;
  }
}

static void first_steps(leak_rk_t *rk, const leak_kernel_t *kernel, double duration_s) {
  size_t j = 0;
  for (size_t b = 0; b < rk->blocks; b++) {
    first_steps_block(&kernel[b], rk->block_end[b] - j, duration_s, rk->a + j, rk->k[0] + j,
                      rk->share_kw + j, rk->kink + j, rk->slope + j, rk->landing + j,
                      rk->h + j);
    j = rk->block_end[b];
  }
}

/* The sums sum_i c_i k_i[j] of the first 1..MAX_STAGES stages, each in
 * one pass over the entries (a pass per term was a load and a store of the
 * sum per term), added left to right as a loop over the terms would. */
#define TERMS1 c[0] * k[0][j]
#define TERMS2 TERMS1 + c[1] * k[1][j]
#define TERMS3 TERMS2 + c[2] * k[2][j]
#define TERMS4 TERMS3 + c[3] * k[3][j]
#define TERMS5 TERMS4 + c[4] * k[4][j]
#define TERMS6 TERMS5 + c[5] * k[5][j]
#define TERMS7 TERMS6 + c[6] * k[6][j]
#define COMBINE(terms, expr)                                                                     \
  case terms:                                                                                    \
    for (size_t j = 0; j < n; j++) {                                                             \
      out[j] = expr;                                                                             \
    }                                                                                            \
    break;
_Static_assert(MAX_STAGES == 7, "one case per stage count");

/* out = base + h sum_{i < terms} c_i k_i, entry by entry: a stage's
 * argument, from the 1 to MAX_STAGES - 1 stages before it. */
static void combine(size_t n, unsigned terms, const double *c, double *const *k,
                    const double *restrict base, const double *restrict h,
                    double *restrict out) {
  switch (terms) {
    COMBINE(1, base[j] + h[j] * (TERMS1))
    COMBINE(2, base[j] + h[j] * (TERMS2))
    COMBINE(3, base[j] + h[j] * (TERMS3))
    COMBINE(4, base[j] + h[j] * (TERMS4))
    COMBINE(5, base[j] + h[j] * (TERMS5))
    COMBINE(6, base[j] + h[j] * (TERMS6))
  default:
    assert(0);
  }
}

/* out = h sum_i c_i k_i over all MAX_STAGES stages (the error estimate:
 * the pair's every stage has a weight in it). */
static void error_sum(size_t n, const double *c, double *const *k, const double *restrict h,
                      double *restrict out) {
  for (size_t j = 0; j < n; j++) {
    out[j] = h[j] * (TERMS7);
  }
}

/* Step 2: stages 2..s at each entry's own step, from k[0] = F(A). The last
 * stage's argument, left in rk->y, is the new solution. */
static void stages(leak_rk_t *rk, const leak_kernel_t *kernel, size_t n) {
  const rk_pair_t *pair = rk->pair;
  for (unsigned s = 1; s < pair->stages; s++) {
    combine(n, s, pair->a[s], rk->k, rk->a, rk->h, rk->y);
    evaluate(rk, kernel, rk->y, rk->k[s]);
  }
}

/* The error estimate h sum e_i k_i of every entry, into rk->sum. */
static void error_estimates(leak_rk_t *rk, size_t n) {
  assert(rk->pair->stages == MAX_STAGES);
  error_sum(n, rk->pair->e, rk->k, rk->h, rk->sum);
}

/* Step 3 for the n entries of one block: accept or reject every
 * step and size the next one, and mark the entries that finished (reached
 * the duration or A_L,max) with t = -1. Every choice is a select and every
 * store unconditional, so that the compiler vectorises the loop; it counts
 * nothing (a count of the finished ones kept GCC from vectorising it). */
typedef struct {
  double cap, duration_s, rel_tol, abs_tol;
} control_limits_t;

/* The arrays are restrict parameters, not locals copied from rk: GCC takes
 * restrict from parameters only, and without it the loop's ten arrays are
 * more than it checks for overlap at run time, so it did not vectorise. */
static void control_block(size_t n, const control_limits_t *lim, double *restrict a,
                          double *restrict t, double *restrict h, double *restrict kink,
                          double *restrict slope, double *restrict landing,
                          double *restrict k0, const double *restrict a_new,
                          const double *restrict err, const double *restrict last) {
  const double cap = lim->cap, duration_s = lim->duration_s;
  const double rel_tol = lim->rel_tol, abs_tol = lim->abs_tol;
  for (size_t j = 0; j < n; j++) {
    /* Every load first and unconditional: a load under a condition could
     * trap, and the compiler would not vectorise. */
    const double a0 = a[j], a1 = a_new[j], f0 = k0[j], f1 = last[j];
    const double t0 = t[j], step = h[j], kink0 = kink[j], slope0 = slope[j];
    const double landing0 = landing[j];
    /* Every test is a comparison of doubles chosen on directly: with int
     * flags between them GCC found no vector type for the loop. */
    const double big = fabs(a0) > fabs(a1) ? fabs(a0) : fabs(a1);
    const double tol = abs_tol + rel_tol * big;
    const double r = fabs(err[j]) / tol; /* accepted: r <= 1 */
    /* SAFETY r^(-1/4), clamped; r = 0 grows most, a NaN r shrinks. */
    const double raw = SAFETY / sqrt(sqrt(r));
    const double ceiling = r <= 1.0 ? GROW : 1.0;
    double factor = raw >= SHRINK ? raw : SHRINK;
    factor = factor > ceiling ? ceiling : factor;
    /* The accepted state: time, rate slope dF/dA, leak, rate, kink (passed
     * once a landing step ended close enough below it). */
    const double t1 = step >= duration_s - t0 ? duration_s : t0 + step;
    const double moved = a1 - a0;
    const double slope1 = moved != 0.0 ? (f1 - f0) / moved : 0.0;
    double kink1 = kink0 - a1 <= LANDED * tol ? INFINITY : kink0;
    kink1 = landing0 != 0.0 ? kink1 : kink0;
    const double tn = r <= 1.0 ? t1 : t0;
    const double an = r <= 1.0 ? a1 : a0;
    const double kn = r <= 1.0 ? f1 : f0;
    const double sn = r <= 1.0 ? slope1 : slope0;
    const double kinkn = r <= 1.0 ? kink1 : kink0;
    /* The next step: the rule's, cut to end at the duration or on the kink. */
    const double left = duration_s - tn;
    double next = step * factor;
    next = next < left ? next : left;
    const double land = landing_step(an, kn, sn, kinkn);
    const double capped = r <= 1.0 ? an : -INFINITY; /* an accepted step at A_L,max */
    a[j] = an;
    k0[j] = kn;
    slope[j] = sn;
    kink[j] = kinkn;
    landing[j] = land < next ? 1.0 : 0.0;
    h[j] = land < next ? land : next;
    /* the mark compaction looks for */
    t[j] = left <= 0.0 ? -1.0 : (capped >= cap ? -1.0 : tn);
  }
}

static void control(leak_rk_t *rk, const leak_kernel_t *kernel, double duration_s,
                    double rel_tol, double abs_tol) {
  size_t j = 0;
  for (size_t b = 0; b < rk->blocks; b++) {
    const control_limits_t lim = {kernel[b].p->max_leak_area_m2, duration_s, rel_tol, abs_tol};
    control_block(rk->block_end[b] - j, &lim, rk->a + j, rk->t + j, rk->h + j, rk->kink + j,
                  rk->slope + j, rk->landing + j, rk->k[0] + j, rk->y + j, rk->sum + j,
                  rk->k[rk->pair->stages - 1] + j);
    j = rk->block_end[b];
  }
}

/* Step 4: the finished entries' results out, the rest packed down in order. */
static size_t compact(leak_rk_t *rk, size_t n) {
  size_t kept = 0, j = 0;
  for (size_t b = 0; b < rk->blocks; b++) {
    for (const size_t end = rk->block_end[b]; j < end; j++) {
      if (rk->t[j] < 0.0) {
        rk->result[rk->entry[j]] = rk->a[j];
        continue;
      }
      rk->a[kept] = rk->a[j];
      rk->t[kept] = rk->t[j];
      rk->h[kept] = rk->h[j];
      rk->kink[kept] = rk->kink[j];
      rk->slope[kept] = rk->slope[j];
      rk->k[0][kept] = rk->k[0][j];
      rk->landing[kept] = rk->landing[j];
      rk->c_p[kept] = rk->c_p[j];
      rk->c_n[kept] = rk->c_n[j];
      rk->share_kw[kept] = rk->share_kw[j];
      rk->entry[kept] = rk->entry[j];
      kept++;
    }
    rk->block_end[b] = kept;
  }
  assert(j == n);
  (void)n;
  return kept;
}

rc_status_t leak_rk_integrate(leak_rk_t *rk, const leak_kernel_t *kernel, size_t blocks,
                              size_t block_length, double *leak_m2, const double *c_p,
                              const double *c_n, const double *share_kw,
                              const unsigned char *running, double duration_s, double rel_tol,
                              double abs_tol, long *rounds) {
  assert(rk != NULL && kernel != NULL && blocks >= 1 && blocks <= RC_ENGINE_MAX_BLOCKS);
  assert(blocks * block_length <= rk->length && duration_s >= 0.0);
  *rounds = 0;
  const size_t moved = pack(rk, kernel, blocks, block_length, leak_m2, c_p, c_n, share_kw,
                            running);
  size_t n = moved;
  if (n == 0 || duration_s == 0.0) {
    return RC_OK;
  }
  evaluate(rk, kernel, rk->a, rk->k[0]);
  first_steps(rk, kernel, duration_s);
  while (n > 0) {
    if (++*rounds > MAX_ROUNDS) {
      return RC_E_SOLVER;
    }
    stages(rk, kernel, n);
    error_estimates(rk, n);
    control(rk, kernel, duration_s, rel_tol, abs_tol);
    n = compact(rk, n);
  }
  for (size_t p = 0; p < moved; p++) {
    leak_m2[rk->moved[p]] = rk->result[rk->moved[p]];
  }
  return RC_OK;
}
