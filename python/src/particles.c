/* reconf.Particles: a particle set as three read-only numpy arrays in the
 * library's struct-of-arrays layout (states[d] and params[d] are one row per
 * dimension, weights one per particle), and its conversions to and from the
 * library's rc_particles_t. Values are checked against a system when a set
 * is used, so that errors name the unit (rc_particles_check_rows). */
#include "ext.h"

#include <math.h>
#include <string.h>

#include <structmember.h>

int ext_set_alloc(ext_set_t *out, const rc_system_t *sys, size_t capacity) {
  const size_t bytes = rc_particles_bytes(sys, capacity);
  out->mem = PyMem_Malloc(bytes);
  if (out->mem == NULL || rc_particles_init(&out->set, sys, capacity, out->mem, bytes) != RC_OK) {
    PyMem_Free(out->mem);
    out->mem = NULL;
    PyErr_NoMemory();
    return -1;
  }
  return 0;
}

void ext_set_free(ext_set_t *set) {
  PyMem_Free(set->mem);
  set->mem = NULL;
}

/* A C-contiguous float64 copy of `obj` with `ndim` dimensions, read-only. */
static PyObject *frozen_copy(PyObject *obj, int ndim, const char *name) {
  PyObject *a = PyArray_FROMANY(obj, NPY_FLOAT64, ndim, ndim,
                                NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ENSURECOPY);
  if (a == NULL) {
    PyErr_Clear();
    char detail[96];
    snprintf(detail, sizeof detail, "must be a %d-D array of numbers%s", ndim,
             ndim == 2 ? " (one row per dimension, one column per particle)" : "");
    return ext_raise(RC_E_SIZE_MISMATCH, name, detail);
  }
  PyArray_CLEARFLAGS((PyArrayObject *)a, NPY_ARRAY_WRITEABLE);
  return a;
}

static npy_intp dim(PyObject *a, int k) { return PyArray_DIM((PyArrayObject *)a, k); }

static int particles_init(PyObject *self, PyObject *args, PyObject *kwargs) {
  static char *keywords[] = {"states", "params", "weights", NULL};
  ext_particles_t *p = (ext_particles_t *)self;
  PyObject *states_obj, *params_obj, *weights_obj = Py_None;
  if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OO|O:Particles", keywords, &states_obj,
                                   &params_obj, &weights_obj)) {
    return -1;
  }
  PyObject *states = frozen_copy(states_obj, 2, "Particles: states");
  PyObject *params = states ? frozen_copy(params_obj, 2, "Particles: params") : NULL;
  PyObject *weights = NULL;
  const npy_intp n = states ? dim(states, 1) : 0;
  if (params != NULL && dim(params, 1) != n) {
    ext_raise(RC_E_SIZE_MISMATCH, "Particles", "states and params must have one column per "
                                               "particle, the same number");
  } else if (params != NULL && weights_obj == Py_None) {
    npy_intp dims[1] = {n};
    weights = PyArray_SimpleNew(1, dims, NPY_FLOAT64);
    for (npy_intp i = 0; weights != NULL && i < n; i++) {
      ((double *)PyArray_DATA((PyArrayObject *)weights))[i] = 1.0 / (double)n;
    }
    if (weights != NULL) {
      PyArray_CLEARFLAGS((PyArrayObject *)weights, NPY_ARRAY_WRITEABLE);
    }
  } else if (params != NULL) {
    weights = frozen_copy(weights_obj, 1, "Particles: weights");
    if (weights != NULL && dim(weights, 0) != n) {
      Py_CLEAR(weights);
      ext_raise(RC_E_SIZE_MISMATCH, "Particles", "weights must have one entry per particle");
    }
  }
  if (weights == NULL) {
    Py_XDECREF(states);
    Py_XDECREF(params);
    return -1;
  }
  Py_XSETREF(p->states, states);
  Py_XSETREF(p->params, params);
  Py_XSETREF(p->weights, weights);
  return 0;
}

static void particles_dealloc(PyObject *self) {
  ext_particles_t *p = (ext_particles_t *)self;
  Py_XDECREF(p->states);
  Py_XDECREF(p->params);
  Py_XDECREF(p->weights);
  Py_TYPE(self)->tp_free(self);
}

static int size_error(const char *detail) {
  ext_raise(RC_E_SIZE_MISMATCH, "particles", detail);
  return -1;
}

/* Shapes against the system, and the particle count. */
static int check_shapes(const rc_system_t *sys, const ext_particles_t *p) {
  char detail[160];
  if ((size_t)dim(p->states, 0) != sys->state_dim || (size_t)dim(p->params, 0) != sys->param_dim) {
    snprintf(detail, sizeof detail,
             "states has %ld rows and params %ld where the system has %zu state and %zu "
             "parameter dimensions",
             (long)dim(p->states, 0), (long)dim(p->params, 0), sys->state_dim, sys->param_dim);
    return size_error(detail);
  }
  const npy_intp n = dim(p->states, 1);
  if (n < 1 || n > RC_MAX_PARTICLES) {
    snprintf(detail, sizeof detail, "%ld particles: 1..%d allowed", (long)n, RC_MAX_PARTICLES);
    ext_raise(RC_E_INVALID_ARG, "particles", detail);
    return -1;
  }
  return 0;
}

/* Copy one array's rows into the set's. */
static void copy_rows(PyObject *a, double *const *rows, size_t count, size_t n) {
  const double *src = PyArray_DATA((PyArrayObject *)a);
  for (size_t d = 0; d < count; d++) {
    memcpy(rows[d], src + d * n, n * sizeof(double));
  }
}

int ext_set_from_arg(const rc_system_t *sys, PyObject *arg, ext_set_t *out) {
  out->mem = NULL;
  if (!PyObject_TypeCheck(arg, &ext_particles_type) || ((ext_particles_t *)arg)->states == NULL) {
    PyErr_SetString(PyExc_TypeError, "expected a reconf.Particles");
    return -1;
  }
  const ext_particles_t *p = (const ext_particles_t *)arg;
  if (check_shapes(sys, p) != 0) {
    return -1;
  }
  const size_t n = (size_t)dim(p->states, 1);
  if (ext_set_alloc(out, sys, n) != 0) {
    return -1;
  }
  rc_particles_t *set = &out->set;
  set->count = n;
  copy_rows(p->states, set->state, sys->state_dim, n);
  copy_rows(p->params, set->param, sys->param_dim, n);
  copy_rows(p->weights, &set->weight, 1, n);
  char why[200] = "";
  rc_status_t st = rc_particles_check_rows(sys, 1, set->state, sys->state_dim, n, why, sizeof why);
  st = st ? st : rc_particles_check_rows(sys, 0, set->param, sys->param_dim, n, why, sizeof why);
  st = st ? st
          : rc_particles_check_values("weights", "particle weights", set->weight, n, why,
                                      sizeof why);
  double sum = 0.0;
  for (size_t i = 0; st == RC_OK && i < n; i++) {
    sum += set->weight[i];
  }
  if (st == RC_OK && !(sum > 0.0 && isfinite(sum))) {
    st = RC_E_INVALID_ARG;
    snprintf(why, sizeof why, "weights: their sum must be positive and finite");
  }
  if (st != RC_OK) {
    ext_set_free(out);
    ext_raise(st, "particles", why);
    return -1;
  }
  /* Equal weights become exactly the library's 1 / n (dividing by their
   * rounded sum would not give it, and plans break ties on weights). */
  int equal = 1;
  for (size_t i = 1; equal && i < n; i++) {
    equal = set->weight[i] == set->weight[0];
  }
  for (size_t i = 0; !equal && i < n; i++) {
    set->weight[i] /= sum;
  }
  if (equal) {
    rc_particles_set_uniform_weights(set);
  }
  return 0;
}

/* A read-only (rows, n) array of the rows' first n entries. */
static PyObject *rows_array(double *const *rows, size_t count, size_t n, int ndim) {
  npy_intp dims[2] = {(npy_intp)count, (npy_intp)n};
  PyObject *a = ndim == 2 ? PyArray_SimpleNew(2, dims, NPY_FLOAT64)
                          : PyArray_SimpleNew(1, dims + 1, NPY_FLOAT64);
  if (a == NULL) {
    return NULL;
  }
  double *dst = PyArray_DATA((PyArrayObject *)a);
  for (size_t d = 0; d < count; d++) {
    memcpy(dst + d * n, rows[d], n * sizeof(double));
  }
  PyArray_CLEARFLAGS((PyArrayObject *)a, NPY_ARRAY_WRITEABLE);
  return a;
}

PyObject *ext_particles_from_set(const rc_particles_t *set) {
  ext_particles_t *p = (ext_particles_t *)ext_particles_type.tp_alloc(&ext_particles_type, 0);
  if (p == NULL) {
    return NULL;
  }
  p->states = rows_array(set->state, set->state_dim, set->count, 2);
  p->params = rows_array(set->param, set->param_dim, set->count, 2);
  p->weights = rows_array(&set->weight, 1, set->count, 1);
  if (p->states == NULL || p->params == NULL || p->weights == NULL) {
    Py_DECREF(p);
    return NULL;
  }
  return (PyObject *)p;
}

static Py_ssize_t particles_len(PyObject *self) {
  const ext_particles_t *p = (const ext_particles_t *)self;
  return p->states ? (Py_ssize_t)dim(p->states, 1) : 0;
}

static PyObject *particles_repr(PyObject *self) {
  const ext_particles_t *p = (const ext_particles_t *)self;
  if (p->states == NULL) {
    return PyUnicode_FromString("<reconf.Particles (empty)>");
  }
  return PyUnicode_FromFormat("<reconf.Particles: %zd particles, %zd states, %zd params>",
                              (Py_ssize_t)dim(p->states, 1), (Py_ssize_t)dim(p->states, 0),
                              (Py_ssize_t)dim(p->params, 0));
}

static PyMemberDef particles_members[] = {
    {"states", T_OBJECT, offsetof(ext_particles_t, states), READONLY,
     "float64 (state_dim, n): one row per state dimension (Scenario.state_labels)"},
    {"params", T_OBJECT, offsetof(ext_particles_t, params), READONLY,
     "float64 (param_dim, n): one row per parameter dimension (Scenario.param_labels)"},
    {"weights", T_OBJECT, offsetof(ext_particles_t, weights), READONLY,
     "float64 (n,): the weights as given (normalised when the set is used)"},
    {NULL, 0, 0, 0, NULL},
};

static PySequenceMethods particles_sequence = {.sq_length = particles_len};

PyTypeObject ext_particles_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "reconf.Particles",
    .tp_basicsize = sizeof(ext_particles_t),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Particles(states, params, weights=None): a particle set, struct-of-arrays.\n"
              "states (state_dim, n) and params (param_dim, n) are copied as float64; weights\n"
              "(n,) default to 1/n. The arrays are read-only. A set is checked when used\n"
              "with a scenario: its shapes must be the system's and every value finite and\n"
              ">= 0 (reconf.InputError otherwise).",
    .tp_new = PyType_GenericNew,
    .tp_init = particles_init,
    .tp_dealloc = particles_dealloc,
    .tp_repr = particles_repr,
    .tp_members = particles_members,
    .tp_as_sequence = &particles_sequence,
};
