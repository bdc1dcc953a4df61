#include "engine_vector.h"

#include <assert.h>
#include <math.h>

/* Element i of every serial vector: NV_DATA_S and NV_LENGTH_S read the
 * content directly, with no call through the table. */
_Static_assert(sizeof(sunrealtype) == sizeof(double), "reconf's leak areas are doubles");

#define DATA(v) NV_DATA_S(v)
#define LEN(v) ((size_t)NV_LENGTH_S(v))

/* z = a x + b y */
static void linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const double *xd = DATA(x), *yd = DATA(y);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(z); i < n; i++) {
    zd[i] = a * xd[i] + b * yd[i];
  }
}

/* z = c */
static void constant(sunrealtype c, N_Vector z) {
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(z); i < n; i++) {
    zd[i] = c;
  }
}

/* z = x * y */
static void product(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = DATA(x), *yd = DATA(y);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(z); i < n; i++) {
    zd[i] = xd[i] * yd[i];
  }
}

/* z = x / y */
static void quotient(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = DATA(x), *yd = DATA(y);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(z); i < n; i++) {
    zd[i] = xd[i] / yd[i];
  }
}

/* z = c x */
static void scale(sunrealtype c, N_Vector x, N_Vector z) {
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(z); i < n; i++) {
    zd[i] = c * xd[i];
  }
}

/* z = |x| */
static void absolute(N_Vector x, N_Vector z) {
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(z); i < n; i++) {
    zd[i] = fabs(xd[i]);
  }
}

/* z = 1 / x */
static void inverse(N_Vector x, N_Vector z) {
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(z); i < n; i++) {
    zd[i] = 1.0 / xd[i];
  }
}

/* z = x + b */
static void add_constant(N_Vector x, sunrealtype b, N_Vector z) {
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (size_t i = 0, n = LEN(z); i < n; i++) {
    zd[i] = xd[i] + b;
  }
}

/* max |x_i|, 0 for an empty vector */
static sunrealtype max_norm(N_Vector x) {
  const double *xd = DATA(x);
  double m = 0.0;
  for (size_t i = 0, n = LEN(x); i < n; i++) {
    const double a = fabs(xd[i]);
    m = a > m ? a : m;
  }
  return m;
}

/* min x_i (the serial vector's value for an empty vector is its largest real) */
static sunrealtype minimum(N_Vector x) {
  const double *xd = DATA(x);
  const size_t n = LEN(x);
  double m = n ? xd[0] : BIG_REAL;
  for (size_t i = 1; i < n; i++) {
    m = xd[i] < m ? xd[i] : m;
  }
  return m;
}

/* sqrt(sum (x_i w_i)^2 / n): the error and convergence tests take this norm
 * several times a step. Four partial sums let the additions overlap. */
static sunrealtype wrms_norm(N_Vector x, N_Vector w) {
  const double *xd = DATA(x), *wd = DATA(w);
  const size_t n = LEN(x);
  double sum[4] = {0.0, 0.0, 0.0, 0.0};
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    for (size_t k = 0; k < 4; k++) {
      const double v = xd[i + k] * wd[i + k];
      sum[k] += v * v;
    }
  }
  for (; i < n; i++) {
    sum[0] += (xd[i] * wd[i]) * (xd[i] * wd[i]);
  }
  return sqrt(((sum[0] + sum[1]) + (sum[2] + sum[3])) / (double)n);
}

/* z = sum_j c_j X_j in one pass; z may be one of the X_j (element-wise
 * reads come before the write of the same element). */
static int linear_combination(int nvec, sunrealtype *c, N_Vector *X, N_Vector z) {
  assert(nvec >= 1);
  double *zd = DATA(z);
  const size_t n = LEN(z);
  for (size_t i = 0; i < n; i++) {
    double s = c[0] * DATA(X[0])[i];
    for (int j = 1; j < nvec; j++) {
      s += c[j] * DATA(X[j])[i];
    }
    zd[i] = s;
  }
  return 0;
}

/* Z_j = a_j x + Y_j for every j */
static int scale_add_multi(int nvec, sunrealtype *a, N_Vector x, N_Vector *Y, N_Vector *Z) {
  assert(nvec >= 1);
  const double *xd = DATA(x);
  const size_t n = LEN(x);
  for (int j = 0; j < nvec; j++) {
    const double *yd = DATA(Y[j]);
    double *zd = DATA(Z[j]);
    for (size_t i = 0; i < n; i++) {
      zd[i] = a[j] * xd[i] + yd[i];
    }
  }
  return 0;
}

void rc_engine_vector_install(N_Vector v) {
  assert(v != NULL && N_VGetVectorID(v) == SUNDIALS_NVEC_SERIAL);
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = product;
  ops->nvdiv = quotient;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_constant;
  ops->nvmaxnorm = max_norm;
  ops->nvmin = minimum;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
}
