#include "reconf/engine.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "engine_kernel.h"
#include "engine_rk.h"
#include "engine_vector.h"

void rc_engine_params_default(rc_engine_params_t *p) {
  assert(p != NULL);
  static const double speed_rpm[] = {0.0, 800.0, 1000.0, 1800.0, 2000.0, 2500.0};
  static const double factor[] = {0.0, 0.1, 0.3, 0.1, 0.5, 1.0}; /* Table 3 */
  *p = (rc_engine_params_t){
      .rated_power_kw = 108.0,
      .min_power_fraction = 0.25,
      .critical_leak_area_m2 = 0.002,
      .max_leak_area_m2 = 0.01,
      .boost_pressure_pa = 1.0e5,
      .ambient_pressure_pa = 1.01325e5,
      .idle_speed_rpm = 1000.0,
      .speed_range_rpm = 800.0,
      .vibration_points = 6,
      .operating_hours = 3.5,
      .rel_tol = 1e-6,
      .abs_tol_m2 = 1e-10,
      /* The default integrator of the leak ODE: this line switches it. The
       * Dormand-Prince pair gave the same plans as CVODE at 5.5 times less
       * cost per group step (docs/performance.md); CVODE stays selectable
       * and is the reference the tests compare with. */
      .integrator = RC_LEAK_INTEGRATOR_DP54,
  };
  memcpy(p->vibration_speed_rpm, speed_rpm, sizeof speed_rpm);
  memcpy(p->vibration_factor, factor, sizeof factor);
}

static inline double kernel_leak_rate(const leak_kernel_t *k, double leak_m2, double share_kw,
                                      double c_p, double c_n) {
  if (leak_m2 >= k->p->max_leak_area_m2) {
    return 0.0; /* Eq. 16's min(.., A_L,max): held once reached */
  }
  return kernel_free_rate(k, leak_m2, share_kw, c_p, c_n);
}

/* g(A) = 1 / (1 + A / A_c), the one expression both public forms use. */
static double retention_of(double critical_m2, double leak_m2) {
  return 1.0 / (1.0 + leak_m2 / critical_m2);
}

double rc_engine_boost_retention(const rc_engine_params_t *p, double leak_m2) {
  assert(p != NULL && p->critical_leak_area_m2 > 0.0);
  return retention_of(p->critical_leak_area_m2, leak_m2);
}

double rc_engine_max_power_of(double rated_kw, double min_fraction, double critical_m2,
                              double leak_m2) {
  assert(critical_m2 > 0.0);
  const double f = min_fraction;
  return rated_kw * (f + (1.0 - f) * retention_of(critical_m2, leak_m2));
}

double rc_engine_max_power_kw(const rc_engine_params_t *p, double leak_m2) {
  assert(p != NULL);
  return rc_engine_max_power_of(p->rated_power_kw, p->min_power_fraction,
                                p->critical_leak_area_m2, leak_m2);
}

double rc_engine_load_fraction(const rc_engine_params_t *p, double leak_m2, double share_kw) {
  assert(share_kw >= 0.0);
  const double u = share_kw / rc_engine_max_power_kw(p, leak_m2);
  return u < 1.0 ? u : 1.0;
}

double rc_engine_vibration_factor(const rc_engine_params_t *p, double speed_rpm) {
  assert(p != NULL && p->vibration_points >= 1);
  return table_vibration(p, speed_rpm);
}

double rc_engine_leak_rate(const rc_engine_params_t *p, double leak_m2, double share_kw,
                           double c_p, double c_n) {
  assert(p != NULL && p->vibration_points >= 1);
  leak_kernel_t k;
  leak_kernel_init(&k, p);
  return kernel_leak_rate(&k, leak_m2, share_kw, c_p, c_n);
}

/* One CVODE instance for vectors of one length. */
typedef struct {
  size_t length;
  void *cvode;
  N_Vector y;
  SUNNonlinearSolver nls;
} cvode_slot_t;

/* Slot lengths fall by this factor from the full length down to
 * SLOT_MIN_LENGTH (or RC_ENGINE_MAX_SLOTS slots): a call integrates its
 * moving entries in the shortest slot that holds them, so the vector work is
 * at most 1.5 times theirs, for at most 3 times one full-length instance's
 * memory. */
#define SLOT_SHRINK 1.5
#define SLOT_MIN_LENGTH 8
#define RC_ENGINE_MAX_SLOTS 48

struct rc_engine_integrator {
  /* Entry k belongs to block k / block_length, which has its own engine
   * parameters and kernel; the tolerances are those of block 0. */
  rc_engine_params_t params[RC_ENGINE_MAX_BLOCKS];
  leak_kernel_t kernel[RC_ENGINE_MAX_BLOCKS];
  size_t blocks;
  size_t block_length;
  size_t length;
  SUNContext ctx;
  cvode_slot_t slot[RC_ENGINE_MAX_SLOTS]; /* slot[0] full length, then shorter */
  size_t slots;
  /* The current call's moving entries (running, below A_L,max), packed in
   * entry order: packed entry j is entry index[j], and the entries of block b
   * are packed[block_end[b-1] .. block_end[b]-1]. Entries from the last
   * block's end to the slot's length are padding that never moves. */
  double *c_p;
  double *c_n;
  double *share_kw;
  double *speed_rpm, *vibration; /* the right-hand side's scratch */
  size_t *index;
  size_t block_end[RC_ENGINE_MAX_BLOCKS];
  long last_steps;
  leak_rk_t *rk; /* the Runge-Kutta pair's workspace, when it is the integrator */
};

/* CVODE right-hand side: one independent leak ODE per packed entry, without
 * the hold at A_L,max. The hold would make the right-hand side jump to zero
 * where a leak reaches A_L,max, and every such jump, at another time for
 * each particle, costs CVODE failed steps. The held solution is the free one
 * clamped at A_L,max (a scalar autonomous ODE's solution is monotone, so once
 * above A_L,max it never comes back), so rc_engine_integrate integrates the
 * free ODE for the entries below A_L,max and clamps the result. */
static int leak_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user_data) {
  (void)t;
  const rc_engine_integrator_t *integ = user_data;
  const double *a = N_VGetArrayPointer(y);
  double *da = N_VGetArrayPointer(ydot);
  size_t j = 0;
  for (size_t b = 0; b < integ->blocks; b++) {
    const size_t end = integ->block_end[b];
    kernel_free_rates(&integ->kernel[b], end - j, a + j, integ->share_kw + j, integ->c_p + j,
                      integ->c_n + j, integ->speed_rpm + j, integ->vibration + j, da + j);
    j = end;
  }
  for (const size_t n = (size_t)NV_LENGTH_S(ydot); j < n; j++) {
    da[j] = 0.0;
  }
  return 0;
}

/* The library prints nothing: failures come back as flags. */
static void silent_error_handler(int code, const char *module, const char *function, char *msg,
                                 void *data) {
  (void)code, (void)module, (void)function, (void)msg, (void)data;
}

static int setup_slot(rc_engine_integrator_t *integ, cvode_slot_t *slot, size_t length) {
  slot->length = length;
  slot->y = N_VNew_Serial((sunindextype)length, integ->ctx);
  if (slot->y == NULL) {
    return -1;
  }
  N_VConst(0.0, slot->y);
  /* Before CVodeInit: CVODE and the nonlinear solver clone y, ops included. */
  rc_engine_vector_install(slot->y);
  slot->cvode = CVodeCreate(CV_ADAMS, integ->ctx); /* the leak ODE is not stiff */
  if (slot->cvode == NULL) {
    return -1;
  }
  int flag = CVodeInit(slot->cvode, leak_rhs, 0.0, slot->y);
  flag = flag ? flag : CVodeSetUserData(slot->cvode, integ);
  flag = flag ? flag : CVodeSetErrHandlerFn(slot->cvode, silent_error_handler, NULL);
  flag = flag ? flag : CVodeSStolerances(slot->cvode, integ->params[0].rel_tol,
                                         integ->params[0].abs_tol_m2);
  flag = flag ? flag : CVodeSetMaxNumSteps(slot->cvode, 20000);
  if (flag == 0) {
    slot->nls = SUNNonlinSol_FixedPoint(slot->y, 0, integ->ctx);
    flag = slot->nls ? CVodeSetNonlinearSolver(slot->cvode, slot->nls) : -1;
  }
  return flag;
}

static void free_slot(cvode_slot_t *slot) {
  if (slot->cvode) {
    CVodeFree(&slot->cvode);
  }
  if (slot->nls) {
    SUNNonlinSolFree(slot->nls);
  }
  if (slot->y) {
    N_VDestroy(slot->y);
  }
}

/* slot[0] has the full length, each next one about 1 / SLOT_SHRINK of it. */
static int setup_slots(rc_engine_integrator_t *integ) {
  size_t length = integ->length;
  integ->slots = 0;
  while (integ->slots < RC_ENGINE_MAX_SLOTS) {
    if (setup_slot(integ, &integ->slot[integ->slots++], length) != 0) {
      return -1;
    }
    const size_t next = (size_t)ceil((double)length / SLOT_SHRINK);
    if (length <= SLOT_MIN_LENGTH || next >= length) {
      break;
    }
    length = next < SLOT_MIN_LENGTH ? SLOT_MIN_LENGTH : next;
  }
  return 0;
}

static int allocate_packed(rc_engine_integrator_t *integ) {
  const size_t n = integ->length;
  integ->c_p = malloc(n * sizeof(double));
  integ->c_n = malloc(n * sizeof(double));
  integ->share_kw = malloc(n * sizeof(double));
  integ->speed_rpm = malloc(n * sizeof(double));
  integ->vibration = malloc(n * sizeof(double));
  integ->index = malloc(n * sizeof(size_t));
  return integ->c_p && integ->c_n && integ->share_kw && integ->speed_rpm && integ->vibration &&
                 integ->index
             ? 0
             : -1;
}

rc_engine_integrator_t *rc_engine_integrator_create(const rc_engine_params_t *params,
                                                    size_t blocks, size_t block_length) {
  if (params == NULL || blocks == 0 || blocks > RC_ENGINE_MAX_BLOCKS || block_length == 0 ||
      block_length > SIZE_MAX / RC_ENGINE_MAX_BLOCKS / sizeof(double) ||
      (unsigned)params[0].integrator >= RC_LEAK_INTEGRATORS) {
    return NULL;
  }
  rc_engine_integrator_t *integ = calloc(1, sizeof *integ);
  if (integ == NULL) {
    return NULL;
  }
  for (size_t b = 0; b < blocks; b++) {
    integ->params[b] = params[b];
    leak_kernel_init(&integ->kernel[b], &integ->params[b]);
  }
  integ->blocks = blocks;
  integ->block_length = block_length;
  integ->length = blocks * block_length;
  int ok;
  if (params[0].integrator == RC_LEAK_INTEGRATOR_CVODE) {
    ok = SUNContext_Create(NULL, &integ->ctx) == 0;
    ok = ok && allocate_packed(integ) == 0;
    ok = ok && setup_slots(integ) == 0;
  } else {
    ok = (integ->rk = leak_rk_create(integ->length, params[0].integrator)) != NULL;
  }
  if (!ok) {
    rc_engine_integrator_destroy(integ);
    return NULL;
  }
  return integ;
}

void rc_engine_integrator_destroy(rc_engine_integrator_t *integ) {
  if (integ == NULL) {
    return;
  }
  for (size_t s = 0; s < integ->slots; s++) {
    free_slot(&integ->slot[s]);
  }
  if (integ->ctx) {
    SUNContext_Free(&integ->ctx);
  }
  leak_rk_destroy(integ->rk);
  free(integ->c_p);
  free(integ->c_n);
  free(integ->share_kw);
  free(integ->speed_rpm);
  free(integ->vibration);
  free(integ->index);
  free(integ);
}

size_t rc_engine_integrator_length(const rc_engine_integrator_t *integ) {
  assert(integ != NULL);
  return integ->length;
}

long rc_engine_integrator_last_steps(const rc_engine_integrator_t *integ) {
  assert(integ != NULL);
  return integ->last_steps;
}

/* The hold at A_L,max (and no negative area) for the entries of running
 * engines; entries of engines that are off stay exact. */
static void clamp_running(double *leak_m2, const unsigned char *running, size_t n, double cap) {
  for (size_t k = 0; k < n; k++) {
    if (running[k]) {
      const double a = leak_m2[k];
      leak_m2[k] = a < 0.0 ? 0.0 : (a > cap ? cap : a);
    }
  }
}

static void clamp_blocks(const rc_engine_integrator_t *integ, double *leak_m2,
                         const unsigned char *running) {
  const size_t len = integ->block_length;
  for (size_t b = 0; b < integ->blocks; b++) {
    clamp_running(leak_m2 + b * len, running + b * len, len, integ->params[b].max_leak_area_m2);
  }
}

/* Packs the moving entries (running and below A_L,max) in entry order into
 * the integrator's arrays and `y`, which has room for all of them; returns
 * their number. Entries that do not move have a zero right-hand side and
 * zero error, so leaving them out changes no other entry's result beyond
 * rounding: CVODE's norms below are taken over the moving entries either way. */
static size_t pack_moving(rc_engine_integrator_t *integ, const double *leak_m2, const double *c_p,
                          const double *c_n, const double *share_kw,
                          const unsigned char *running) {
  size_t j = 0;
  for (size_t b = 0; b < integ->blocks; b++) {
    const double cap = integ->params[b].max_leak_area_m2;
    const size_t end = (b + 1) * integ->block_length;
    for (size_t k = b * integ->block_length; k < end; k++) {
      if (running[k] && leak_m2[k] < cap) {
        integ->index[j] = k;
        integ->c_p[j] = c_p[k];
        integ->c_n[j] = c_n[k];
        integ->share_kw[j] = share_kw[k];
        j++;
      }
    }
    integ->block_end[b] = j;
  }
  return j;
}

/* The shortest slot with room for `active` entries. */
static cvode_slot_t *slot_for(rc_engine_integrator_t *integ, size_t active) {
  size_t s = integ->slots - 1;
  while (s > 0 && integ->slot[s].length < active) {
    s--;
  }
  return &integ->slot[s];
}

/* Padding entries have zero error and would dilute CVODE's weighted RMS norm
 * by sqrt(active / length); scaling both tolerances by that factor gives
 * exactly the norm over the moving entries. */
static int set_tolerances(const rc_engine_integrator_t *integ, cvode_slot_t *slot,
                          size_t active) {
  const double scale = sqrt((double)active / (double)slot->length);
  return CVodeSStolerances(slot->cvode, integ->params[0].rel_tol * scale,
                           integ->params[0].abs_tol_m2 * scale);
}

/* The Runge-Kutta pair's path of rc_engine_integrate (engine_rk.h): the
 * same packing, hold and clamping; `flag` 0, or -1 when it fails. */
static rc_status_t integrate_rk(rc_engine_integrator_t *integ, double *leak_m2,
                                const double *c_p, const double *c_n, const double *share_kw,
                                const unsigned char *running, double duration_s, int *flag) {
  const rc_engine_params_t *p = &integ->params[0];
  const rc_status_t st =
      leak_rk_integrate(integ->rk, integ->kernel, integ->blocks, integ->block_length, leak_m2,
                        c_p, c_n, share_kw, running, duration_s, p->rel_tol, p->abs_tol_m2,
                        &integ->last_steps);
  if (flag != NULL) {
    *flag = st == RC_OK ? 0 : -1;
  }
  if (st == RC_OK) {
    clamp_blocks(integ, leak_m2, running);
  }
  return st;
}

rc_status_t rc_engine_integrate(rc_engine_integrator_t *integ, double *leak_m2,
                                const double *c_p, const double *c_n, const double *share_kw,
                                const unsigned char *running, double duration_s,
                                int *cvode_flag) {
  if (integ == NULL || leak_m2 == NULL || c_p == NULL || c_n == NULL || share_kw == NULL ||
      running == NULL || !(duration_s >= 0.0) || !isfinite(duration_s)) {
    return RC_E_INVALID_ARG;
  }
  if (integ->rk != NULL) {
    return integrate_rk(integ, leak_m2, c_p, c_n, share_kw, running, duration_s, cvode_flag);
  }
  const size_t active = pack_moving(integ, leak_m2, c_p, c_n, share_kw, running);
  integ->last_steps = 0;
  if (active == 0 || duration_s == 0.0) {
    clamp_blocks(integ, leak_m2, running);
    return RC_OK;
  }
  cvode_slot_t *slot = slot_for(integ, active);
  double *y = N_VGetArrayPointer(slot->y);
  for (size_t j = 0; j < slot->length; j++) {
    y[j] = j < active ? leak_m2[integ->index[j]] : 0.0;
  }
  sunrealtype t = 0.0;
  int flag = CVodeReInit(slot->cvode, 0.0, slot->y);
  flag = flag ? flag : set_tolerances(integ, slot, active);
  flag = flag ? flag : CVodeSetStopTime(slot->cvode, duration_s);
  flag = flag ? flag : CVode(slot->cvode, duration_s, slot->y, &t, CV_NORMAL);
  if (cvode_flag != NULL) {
    *cvode_flag = flag;
  }
  if (flag < 0) {
    return RC_E_SOLVER;
  }
  CVodeGetNumSteps(slot->cvode, &integ->last_steps);
  for (size_t j = 0; j < active; j++) {
    leak_m2[integ->index[j]] = y[j];
  }
  clamp_blocks(integ, leak_m2, running);
  return RC_OK;
}

/* RK4 over one block of entries sharing `params`. */
static void rk4_block(const rc_engine_params_t *params, double *leak_m2, const double *c_p,
                      const double *c_n, const double *share_kw, const unsigned char *running,
                      size_t n, double duration_s, unsigned substeps) {
  const double h = duration_s / substeps;
  const double cap = params->max_leak_area_m2;
  leak_kernel_t kernel;
  leak_kernel_init(&kernel, params);
  for (size_t k = 0; k < n; k++) {
    if (!running[k]) {
      continue;
    }
    double a = leak_m2[k];
    for (unsigned s = 0; s < substeps && a < cap; s++) {
      const double k1 = kernel_free_rate(&kernel, a, share_kw[k], c_p[k], c_n[k]);
      const double k2 = kernel_free_rate(&kernel, a + 0.5 * h * k1, share_kw[k], c_p[k], c_n[k]);
      const double k3 = kernel_free_rate(&kernel, a + 0.5 * h * k2, share_kw[k], c_p[k], c_n[k]);
      const double k4 = kernel_free_rate(&kernel, a + h * k3, share_kw[k], c_p[k], c_n[k]);
      a += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    leak_m2[k] = a < 0.0 ? 0.0 : (a > cap ? cap : a);
  }
}

rc_status_t rc_engine_integrate_rk4(const rc_engine_params_t *params, size_t blocks,
                                    double *leak_m2, const double *c_p, const double *c_n,
                                    const double *share_kw, const unsigned char *running,
                                    size_t block_length, double duration_s, unsigned substeps) {
  if (params == NULL || leak_m2 == NULL || c_p == NULL || c_n == NULL || share_kw == NULL ||
      running == NULL || substeps == 0 || blocks == 0 || !(duration_s >= 0.0) ||
      !isfinite(duration_s)) {
    return RC_E_INVALID_ARG;
  }
  for (size_t b = 0; b < blocks; b++) {
    const size_t off = b * block_length;
    rk4_block(&params[b], leak_m2 + off, c_p + off, c_n + off, share_kw + off, running + off,
              block_length, duration_s, substeps);
  }
  return RC_OK;
}
