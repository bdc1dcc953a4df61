/* The engine integrator's vector kernels (lib/src/engine_vector.h): each
 * replaced operation against SUNDIALS' own serial implementation, on vectors
 * with awkward lengths (not a multiple of 4) and values of both signs. */
#include "unit.h"

#include <math.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "engine_vector.h"
#include "reconf/rng.h"

#define LENGTHS 5
static const sunindextype lengths[LENGTHS] = {1, 3, 4, 7, 203};

typedef struct {
  SUNContext ctx;
  N_Vector plain[4]; /* SUNDIALS' serial operations */
  N_Vector fast[4];  /* the same values, reconf's kernels installed */
} vectors_t;

/* Four pairs of equal vectors of length n with values in [-2, 2) (the
 * first pair kept away from zero for the division and the inverse). */
static void make_vectors(vectors_t *v, sunindextype n, uint64_t seed) {
  assert_int_equal(SUNContext_Create(NULL, &v->ctx), 0);
  rc_rng_t rng;
  rc_rng_seed(&rng, seed);
  for (int k = 0; k < 4; k++) {
    v->plain[k] = N_VNew_Serial(n, v->ctx);
    v->fast[k] = N_VNew_Serial(n, v->ctx);
    assert_non_null(v->plain[k]);
    assert_non_null(v->fast[k]);
    rc_engine_vector_install(v->fast[k]);
    for (sunindextype i = 0; i < n; i++) {
      double x = 4.0 * rc_rng_uniform(&rng) - 2.0;
      if (k == 0) {
        x = x < 0.0 ? x - 0.1 : x + 0.1;
      }
      NV_Ith_S(v->plain[k], i) = NV_Ith_S(v->fast[k], i) = x;
    }
  }
}

static void free_vectors(vectors_t *v) {
  for (int k = 0; k < 4; k++) {
    N_VDestroy(v->plain[k]);
    N_VDestroy(v->fast[k]);
  }
  SUNContext_Free(&v->ctx);
}

static void assert_same_values(N_Vector a, N_Vector b) {
  assert_int_equal(NV_LENGTH_S(a), NV_LENGTH_S(b));
  for (sunindextype i = 0; i < NV_LENGTH_S(a); i++) {
    assert_true(NV_Ith_S(a, i) == NV_Ith_S(b, i));
  }
}

static void install_replaces_the_operations_and_keeps_the_rest(void **state) {
  (void)state;
  vectors_t v;
  make_vectors(&v, 7, 1);
  N_Vector_Ops plain = v.plain[0]->ops, fast = v.fast[0]->ops;
  assert_true(fast->nvlinearsum != plain->nvlinearsum);
  assert_true(fast->nvwrmsnorm != plain->nvwrmsnorm);
  assert_non_null(fast->nvlinearcombination);
  assert_non_null(fast->nvscaleaddmulti);
  assert_true(fast->nvclone == plain->nvclone);
  assert_true(fast->nvgetarraypointer == plain->nvgetarraypointer);
  /* A clone (as CVODE makes of its state vector) carries the kernels. */
  N_Vector c = N_VClone(v.fast[0]);
  assert_true(c->ops->nvlinearsum == fast->nvlinearsum);
  N_VDestroy(c);
  free_vectors(&v);
}

static void element_wise_operations_equal_the_serial_vector_bit_for_bit(void **state) {
  (void)state;
  const double coefficients[][2] = {{1.0, 1.0}, {1.0, -1.0}, {-1.0, 1.0}, {0.3, -2.5}, {2.0, 0.0}};
  for (int l = 0; l < LENGTHS; l++) {
    vectors_t v;
    make_vectors(&v, lengths[l], 10 + (uint64_t)l);
    N_Vector *p = v.plain, *f = v.fast;
    for (int c = 0; c < 5; c++) {
      const double a = coefficients[c][0], b = coefficients[c][1];
      N_VLinearSum(a, p[0], b, p[1], p[2]);
      N_VLinearSum(a, f[0], b, f[1], f[2]);
      assert_same_values(p[2], f[2]);
      N_VLinearSum(a, p[2], b, p[1], p[2]); /* in place, as CVODE does */
      N_VLinearSum(a, f[2], b, f[1], f[2]);
      assert_same_values(p[2], f[2]);
      N_VScale(a * b, p[1], p[3]);
      N_VScale(a * b, f[1], f[3]);
      assert_same_values(p[3], f[3]);
      N_VAddConst(p[1], b, p[3]);
      N_VAddConst(f[1], b, f[3]);
      assert_same_values(p[3], f[3]);
      N_VConst(a, p[3]);
      N_VConst(a, f[3]);
      assert_same_values(p[3], f[3]);
    }
    N_VProd(p[0], p[1], p[2]);
    N_VProd(f[0], f[1], f[2]);
    assert_same_values(p[2], f[2]);
    N_VDiv(p[1], p[0], p[2]);
    N_VDiv(f[1], f[0], f[2]);
    assert_same_values(p[2], f[2]);
    N_VAbs(p[1], p[2]);
    N_VAbs(f[1], f[2]);
    assert_same_values(p[2], f[2]);
    N_VInv(p[0], p[2]);
    N_VInv(f[0], f[2]);
    assert_same_values(p[2], f[2]);
    free_vectors(&v);
  }
}

static void reductions_equal_the_serial_vector(void **state) {
  (void)state;
  for (int l = 0; l < LENGTHS; l++) {
    vectors_t v;
    make_vectors(&v, lengths[l], 20 + (uint64_t)l);
    N_Vector *p = v.plain, *f = v.fast;
    assert_true(N_VMaxNorm(p[1]) == N_VMaxNorm(f[1]));
    assert_true(N_VMin(p[1]) == N_VMin(f[1]));
    /* The norm sums in another order: equal to rounding. */
    const double plain = N_VWrmsNorm(p[1], p[2]), fast = N_VWrmsNorm(f[1], f[2]);
    assert_true(plain > 0.0);
    assert_close(fast, plain, 1e-14, 0.0);
    free_vectors(&v);
  }
}

static void fused_operations_equal_the_serial_vector_fallback(void **state) {
  (void)state;
  for (int l = 0; l < LENGTHS; l++) {
    vectors_t v;
    make_vectors(&v, lengths[l], 30 + (uint64_t)l);
    N_Vector *p = v.plain, *f = v.fast;
    sunrealtype c[3] = {0.5, -1.25, 3.0};
    /* The serial vector without fused operations falls back to scale and
     * linear-sum calls; ours is one pass, summing in the same order. */
    N_VLinearCombination(3, c, p, p[3]);
    N_VLinearCombination(3, c, f, f[3]);
    for (sunindextype i = 0; i < lengths[l]; i++) {
      assert_close(NV_Ith_S(f[3], i), NV_Ith_S(p[3], i), 1e-15, 1e-15);
    }
    N_VLinearCombination(3, c, p, p[0]); /* the result in the first input */
    N_VLinearCombination(3, c, f, f[0]);
    for (sunindextype i = 0; i < lengths[l]; i++) {
      assert_close(NV_Ith_S(f[0], i), NV_Ith_S(p[0], i), 1e-15, 1e-15);
    }
    N_Vector py[2] = {p[1], p[2]}, fy[2] = {f[1], f[2]};
    N_VScaleAddMulti(2, c, p[3], py, py);
    N_VScaleAddMulti(2, c, f[3], fy, fy);
    assert_same_values(p[1], f[1]);
    assert_same_values(p[2], f[2]);
    free_vectors(&v);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(install_replaces_the_operations_and_keeps_the_rest),
      cmocka_unit_test(element_wise_operations_equal_the_serial_vector_bit_for_bit),
      cmocka_unit_test(reductions_equal_the_serial_vector),
      cmocka_unit_test(fused_operations_equal_the_serial_vector_fallback),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
