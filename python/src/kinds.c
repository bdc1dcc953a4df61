/* Kinds written in Python (docs/python.md, "Kinds in Python"): a
 * reconf._reconf.KindTable is one C kind table (kind.h) whose functions
 * are trampolines into the methods of a Python object, a reconf.Kind.
 *
 * A kind's functions are given only a unit's block, so the block carries
 * what they need: its first 8 bytes hold the address of the KindTable (the
 * Scenario that parsed with it keeps it alive), then one double per key.
 * The table's defaults are data (kind.h's default_block), since no C
 * function can know which Python kind a fresh block is for.
 *
 * The planner runs without the GIL, on one thread or several: every
 * trampoline takes it (PyGILState_Ensure). User code can fail in ways a C
 * kind cannot (an exception, a wrong shape or dtype, a NaN): the first
 * failure is kept in the table as a reconf.KindError naming the kind and the
 * call; the step then returns RC_E_SOLVER (the planner and the chain stop on
 * it) and the functions without an error return give a safe value (no
 * capacity, failed) without calling Python again. The binding that ran the
 * library raises the kept error when the library returns
 * (ext_kinds_raise), so a failure is never a crash nor a silent plan. */
#include "ext.h"

#include <math.h>
#include <stdarg.h>
#include <string.h>

PyObject *ext_kind_error;

struct ext_kind {
  PyObject_HEAD
  rc_kind_t table;
  PyObject *py;      /* the reconf.Kind instance */
  PyObject *strings; /* list of bytes: every C string the table points at */
  PyObject *key_names; /* tuple of str, key order */
  rc_kind_key_t key[RC_KIND_MAX_KEYS];
  rc_kind_state_t state[RC_KIND_MAX_STATES];
  rc_kind_param_t param[RC_KIND_MAX_PARAMS];
  rc_kind_block_t defaults;
  size_t rating_offset;
  PyObject *error; /* the first KindError since the last reset, or NULL */
  char why[256];   /* check()'s first refusal since the reset, for the parser's message */
};

/* The block's layout: the table's address, then key i's value. */
#define OWNER_BYTES 8
#define KEY_OFFSET(i) (OWNER_BYTES + (size_t)(i) * sizeof(double))

static ext_kind_t *owner(const rc_kind_block_t *b) {
  ext_kind_t *k;
  memcpy(&k, b->bytes, sizeof k);
  return k;
}

/* --- Errors --- */

/* Keep `message` as the kind's first error (a KindError with attributes
 * kind and call, the pending Python exception, if any, as its cause). */
static void record_message(ext_kind_t *k, const char *call, PyObject *message) {
  PyObject *exc = NULL, *type = NULL, *value = NULL, *tb = NULL;
  PyErr_Fetch(&type, &value, &tb);
  PyErr_NormalizeException(&type, &value, &tb);
  if (k->error == NULL && message != NULL) {
    exc = PyObject_CallOneArg(ext_kind_error, message);
    if (exc != NULL) {
      PyObject *kind = PyUnicode_FromString(k->table.name), *c = PyUnicode_FromString(call);
      if (kind && c) {
        PyObject_SetAttrString(exc, "kind", kind);
        PyObject_SetAttrString(exc, "call", c);
        PyObject_SetAttrString(exc, "status", Py_None);
        PyObject_SetAttrString(exc, "code", Py_None);
      }
      Py_XDECREF(kind);
      Py_XDECREF(c);
      if (value != NULL) {
        if (tb != NULL) {
          PyException_SetTraceback(value, tb);
        }
        PyException_SetCause(exc, Py_NewRef(value));
      }
      k->error = exc;
    }
  }
  PyErr_Clear();
  Py_XDECREF(type);
  Py_XDECREF(value);
  Py_XDECREF(tb);
}

/* The pending exception, as "kind 'x', call 'step': ValueError: ...". */
static void record_exception(ext_kind_t *k, const char *call) {
  PyObject *type = NULL, *value = NULL, *tb = NULL;
  PyErr_Fetch(&type, &value, &tb);
  PyErr_NormalizeException(&type, &value, &tb);
  PyObject *text = value ? PyObject_Str(value) : NULL;
  if (text == NULL) {
    PyErr_Clear();
    text = PyUnicode_FromString("(no message)");
  }
  PyObject *message = text ? PyUnicode_FromFormat("kind '%s', call '%s': %s: %U", k->table.name,
                                                  call, type ? ((PyTypeObject *)type)->tp_name
                                                             : "error",
                                                  text)
                           : NULL;
  Py_XDECREF(text);
  PyErr_Restore(type, value, tb);
  record_message(k, call, message);
  Py_XDECREF(message);
}

/* A failure of the returned value (no exception of the user's). */
static void record_format(ext_kind_t *k, const char *call, const char *fmt, ...) {
  char detail[256];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(detail, sizeof detail, fmt, ap);
  va_end(ap);
  PyObject *message =
      PyUnicode_FromFormat("kind '%s', call '%s': %s", k->table.name, call, detail);
  record_message(k, call, message);
  Py_XDECREF(message);
}

/* --- Arguments and results --- */

/* Key values of one unit: {name: float}, read-only. */
static PyObject *unit_keys(const ext_kind_t *k, const rc_kind_block_t *b) {
  PyObject *d = PyDict_New();
  for (size_t i = 0; d != NULL && i < k->table.keys; i++) {
    PyObject *v = PyFloat_FromDouble(rc_kind_value(b, KEY_OFFSET(i)));
    if (v == NULL || PyDict_SetItem(d, PyTuple_GET_ITEM(k->key_names, (Py_ssize_t)i), v) != 0) {
      Py_XDECREF(v);
      Py_CLEAR(d);
      break;
    }
    Py_DECREF(v);
  }
  PyObject *proxy = d ? PyDictProxy_New(d) : NULL;
  Py_XDECREF(d);
  return proxy;
}

/* Key values of a group's units: {name: float64 (units,)}, read-only. */
static PyObject *group_keys(const ext_kind_t *k, const rc_kind_block_t *const *blocks,
                            size_t units) {
  PyObject *d = PyDict_New();
  for (size_t i = 0; d != NULL && i < k->table.keys; i++) {
    npy_intp dims[1] = {(npy_intp)units};
    PyObject *a = PyArray_SimpleNew(1, dims, NPY_FLOAT64);
    if (a != NULL) {
      for (size_t u = 0; u < units; u++) {
        ((double *)PyArray_DATA((PyArrayObject *)a))[u] = rc_kind_value(blocks[u], KEY_OFFSET(i));
      }
      PyArray_CLEARFLAGS((PyArrayObject *)a, NPY_ARRAY_WRITEABLE);
    }
    if (a == NULL || PyDict_SetItem(d, PyTuple_GET_ITEM(k->key_names, (Py_ssize_t)i), a) != 0) {
      Py_XDECREF(a);
      Py_CLEAR(d);
      break;
    }
    Py_DECREF(a);
  }
  PyObject *proxy = d ? PyDictProxy_New(d) : NULL;
  Py_XDECREF(d);
  return proxy;
}

static PyObject *new_array(int ndim, const npy_intp *dims, int type) {
  return PyArray_SimpleNew(ndim, (npy_intp *)dims, type);
}

static void shape_text(char *buf, size_t size, int ndim, const npy_intp *dims) {
  int len = snprintf(buf, size, "(");
  for (int d = 0; d < ndim && len >= 0 && (size_t)len < size; d++) {
    len += snprintf(buf + len, size - (size_t)len, "%s%ld%s", d ? ", " : "", (long)dims[d],
                    ndim == 1 ? "," : "");
  }
  if (len >= 0 && (size_t)len < size) {
    snprintf(buf + len, size - (size_t)len, ")");
  }
}

/* The user's result as a float64 array of exactly `dims`, every value
 * finite and >= 0; NULL with the error recorded otherwise. */
static PyArrayObject *float_result(ext_kind_t *k, const char *call, PyObject *result, int ndim,
                                   const npy_intp *dims, const char *what) {
  if (result == NULL) {
    record_exception(k, call);
    return NULL;
  }
  PyArrayObject *any = (PyArrayObject *)PyArray_FROM_O(result);
  if (any == NULL) {
    record_exception(k, call);
    return NULL;
  }
  if (!(PyArray_ISFLOAT(any) || PyArray_ISINTEGER(any) || PyArray_ISBOOL(any)) ||
      PyArray_ISCOMPLEX(any)) {
    PyObject *dtype = PyObject_Str((PyObject *)PyArray_DESCR(any));
    record_format(k, call, "returned an array of dtype %s where real numbers (float64) were "
                           "expected", dtype ? PyUnicode_AsUTF8(dtype) : "?");
    Py_XDECREF(dtype);
    Py_DECREF(any);
    return NULL;
  }
  int same = PyArray_NDIM(any) == ndim;
  for (int d = 0; same && d < ndim; d++) {
    same = PyArray_DIM(any, d) == dims[d];
  }
  if (!same) {
    char got[96], want[96];
    shape_text(got, sizeof got, PyArray_NDIM(any), PyArray_DIMS(any));
    shape_text(want, sizeof want, ndim, dims);
    record_format(k, call, "returned shape %s where %s (%s) was expected", got, want, what);
    Py_DECREF(any);
    return NULL;
  }
  PyArrayObject *a = (PyArrayObject *)PyArray_FROM_OTF((PyObject *)any, NPY_FLOAT64,
                                                       NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST);
  Py_DECREF(any);
  if (a == NULL) {
    record_exception(k, call);
    return NULL;
  }
  const double *v = PyArray_DATA(a);
  for (npy_intp i = 0; i < PyArray_SIZE(a); i++) {
    if (!isfinite(v[i]) || v[i] < 0.0) {
      record_format(k, call, "returned %s at flat index %ld of its %s (every value must be "
                             "finite and >= 0)",
                    isnan(v[i]) ? "NaN" : isfinite(v[i]) ? "a negative value" : "an infinity",
                    (long)i, what);
      Py_DECREF(a);
      return NULL;
    }
  }
  return a;
}

/* The user's failed() as a bool array (n,). */
static PyArrayObject *bool_result(ext_kind_t *k, const char *call, PyObject *result, npy_intp n) {
  if (result == NULL) {
    record_exception(k, call);
    return NULL;
  }
  PyArrayObject *a = (PyArrayObject *)PyArray_FROM_OTF(result, NPY_NOTYPE, NPY_ARRAY_IN_ARRAY);
  if (a == NULL) {
    record_exception(k, call);
    return NULL;
  }
  if (!PyArray_ISBOOL(a) || PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) != n) {
    char got[96];
    shape_text(got, sizeof got, PyArray_NDIM(a), PyArray_DIMS(a));
    PyObject *dtype = PyObject_Str((PyObject *)PyArray_DESCR(a));
    record_format(k, call, "returned a %s array of shape %s where a bool array of shape (%ld,) "
                           "was expected", dtype ? PyUnicode_AsUTF8(dtype) : "?", got, (long)n);
    Py_XDECREF(dtype);
    Py_DECREF(a);
    return NULL;
  }
  return a;
}

/* A (states, n) float64 array of one unit's states x[d][i]. */
static PyObject *unit_states(const ext_kind_t *k, const double *const *x, size_t n) {
  npy_intp dims[2] = {(npy_intp)k->table.states, (npy_intp)n};
  PyObject *a = new_array(2, dims, NPY_FLOAT64);
  for (size_t d = 0; a != NULL && d < k->table.states; d++) {
    memcpy((double *)PyArray_DATA((PyArrayObject *)a) + d * n, x[d], n * sizeof(double));
  }
  return a;
}

/* kind.<method>(args...): a new reference or NULL (exception pending). */
static PyObject *call(ext_kind_t *k, const char *method, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  PyObject *args = Py_VaBuildValue(fmt, ap);
  va_end(ap);
  PyObject *fn = args ? PyObject_GetAttrString(k->py, method) : NULL;
  PyObject *out = fn ? PyObject_Call(fn, args, NULL) : NULL;
  Py_XDECREF(fn);
  Py_XDECREF(args);
  return out;
}

/* --- Capacity and failure --- */

/* capacity(x (states, n), keys) -> (n,) into out; 0 on success. */
static int capacity_of(ext_kind_t *k, const rc_kind_block_t *b, const double *const *x, size_t n,
                       PyArrayObject **out) {
  PyObject *xs = unit_states(k, x, n), *keys = unit_keys(k, b);
  PyObject *r = xs && keys ? call(k, "capacity", "(OO)", xs, keys) : NULL;
  const npy_intp dims[1] = {(npy_intp)n};
  *out = float_result(k, "capacity", r, 1, dims, "capacities, one per particle");
  Py_XDECREF(r);
  Py_XDECREF(xs);
  Py_XDECREF(keys);
  return *out ? 0 : -1;
}

static PyArrayObject *failed_of(ext_kind_t *k, const rc_kind_block_t *b, const double *const *x,
                                size_t n) {
  PyObject *xs = unit_states(k, x, n), *keys = unit_keys(k, b);
  PyObject *r = xs && keys ? call(k, "failed", "(OO)", xs, keys) : NULL;
  PyArrayObject *a = bool_result(k, "failed", r, (npy_intp)n);
  Py_XDECREF(r);
  Py_XDECREF(xs);
  Py_XDECREF(keys);
  return a;
}

static double t_capacity(const rc_kind_block_t *b, const double *x) {
  ext_kind_t *k = owner(b);
  double kw = 0.0;
  PyGILState_STATE g = PyGILState_Ensure();
  const double *rows[RC_KIND_MAX_STATES];
  for (size_t d = 0; d < k->table.states; d++) {
    rows[d] = &x[d];
  }
  PyArrayObject *a;
  if (k->error == NULL && capacity_of(k, b, rows, 1, &a) == 0) {
    kw = ((const double *)PyArray_DATA(a))[0];
    Py_DECREF(a);
  }
  PyGILState_Release(g);
  return kw;
}

static void t_capacity_add(const rc_kind_block_t *b, const double *const *x, size_t n,
                           double *acc) {
  ext_kind_t *k = owner(b);
  PyGILState_STATE g = PyGILState_Ensure();
  PyArrayObject *a;
  if (k->error == NULL && capacity_of(k, b, x, n, &a) == 0) {
    const double *kw = PyArray_DATA(a);
    for (size_t i = 0; i < n; i++) {
      acc[i] += kw[i];
    }
    Py_DECREF(a);
  }
  PyGILState_Release(g);
}

static int t_failed(const rc_kind_block_t *b, const double *x) {
  ext_kind_t *k = owner(b);
  int failed = 1; /* after an error: carries nothing */
  PyGILState_STATE g = PyGILState_Ensure();
  const double *rows[RC_KIND_MAX_STATES];
  for (size_t d = 0; d < k->table.states; d++) {
    rows[d] = &x[d];
  }
  PyArrayObject *a = k->error == NULL ? failed_of(k, b, rows, 1) : NULL;
  if (a != NULL) {
    failed = ((const npy_bool *)PyArray_DATA(a))[0] != 0;
    Py_DECREF(a);
  }
  PyGILState_Release(g);
  return failed;
}

static void t_running_set(const rc_kind_block_t *b, const double *const *x, size_t n,
                          unsigned bit, unsigned *mask) {
  ext_kind_t *k = owner(b);
  PyGILState_STATE g = PyGILState_Ensure();
  PyArrayObject *a = k->error == NULL ? failed_of(k, b, x, n) : NULL;
  if (a != NULL) {
    const npy_bool *f = PyArray_DATA(a);
    for (size_t i = 0; i < n; i++) {
      mask[i] |= f[i] ? 0u : 1u << bit;
    }
    Py_DECREF(a);
  }
  PyGILState_Release(g);
}

/* --- Scalars of a unit: rating, bounds, wear, the check --- */

static double t_rating(const rc_kind_block_t *b) {
  return rc_kind_value(b, owner(b)->rating_offset);
}

/* kind.<method>(keys) -> a finite float >= 0 (0 after an error). */
static double unit_scalar(const rc_kind_block_t *b, const char *method) {
  ext_kind_t *k = owner(b);
  double v = 0.0;
  PyGILState_STATE g = PyGILState_Ensure();
  if (k->error == NULL) {
    PyObject *keys = unit_keys(k, b);
    PyObject *r = keys ? call(k, method, "(O)", keys) : NULL;
    PyArrayObject *a = float_result(k, method, r, 0, NULL, "a number");
    if (a != NULL) {
      v = *(const double *)PyArray_DATA(a);
      Py_DECREF(a);
    }
    Py_XDECREF(r);
    Py_XDECREF(keys);
  }
  PyGILState_Release(g);
  return v;
}

static double t_new_capacity(const rc_kind_block_t *b) { return unit_scalar(b, "new_capacity"); }

static double t_worst_capacity(const rc_kind_block_t *b) {
  return unit_scalar(b, "worst_capacity");
}

/* wear_range(d, keys) -> None or (new, failed), two finite numbers that
 * differ. */
static int t_wear_range(const rc_kind_block_t *b, size_t d, double *new_value,
                        double *failed_value) {
  ext_kind_t *k = owner(b);
  int has = 0;
  PyGILState_STATE g = PyGILState_Ensure();
  if (k->error == NULL) {
    PyObject *keys = unit_keys(k, b);
    PyObject *r = keys ? call(k, "wear_range", "(nO)", (Py_ssize_t)d, keys) : NULL;
    double lo = 0.0, hi = 0.0;
    if (r == NULL) {
      record_exception(k, "wear_range");
    } else if (r != Py_None) {
      if (!PyArg_ParseTuple(r, "dd", &lo, &hi) || !isfinite(lo) || !isfinite(hi) || lo == hi) {
        PyErr_Clear();
        record_format(k, "wear_range", "returned something other than None or (new, failed), "
                                       "two finite numbers that differ, for state %zu", d);
      } else {
        *new_value = lo, *failed_value = hi, has = 1;
      }
    }
    Py_XDECREF(r);
    Py_XDECREF(keys);
  }
  PyGILState_Release(g);
  return has;
}

/* check(keys, steps, max_load) -> None (it works) or a str (why not). */
static int t_check(const rc_kind_block_t *b, size_t steps, double max_load, const char **why) {
  ext_kind_t *k = owner(b);
  int ok = 0;
  PyGILState_STATE g = PyGILState_Ensure();
  /* The parser asks again with keys at their defaults to find the key at
   * fault, and quotes the first refusal: that one is kept until the reset. */
  const int first = k->why[0] == '\0';
  if (k->error == NULL) {
    PyObject *keys = unit_keys(k, b);
    PyObject *r = keys ? call(k, "check", "(Ond)", keys, (Py_ssize_t)steps, max_load) : NULL;
    if (r == NULL) {
      record_exception(k, "check");
    } else if (r == Py_None) {
      ok = 1;
    } else if (PyUnicode_Check(r)) {
      if (first) {
        snprintf(k->why, sizeof k->why, "%s", PyUnicode_AsUTF8(r));
      }
    } else {
      record_format(k, "check", "returned %s where None or a str was expected",
                    Py_TYPE(r)->tp_name);
    }
    Py_XDECREF(r);
    Py_XDECREF(keys);
  }
  if (!ok && k->why[0] == '\0') {
    snprintf(k->why, sizeof k->why, "the kind's check() failed (the KindError says why)");
  }
  *why = k->why;
  PyGILState_Release(g);
  return ok;
}

/* --- The step --- */

/* The group's states (units, states, n), parameters (units, params, n),
 * loads and fractions (units, n) and running (units,). */
static int step_arrays(const ext_kind_t *k, const rc_kind_step_t *s, PyObject **x, PyObject **th,
                       PyObject **load, PyObject **frac, PyObject **run) {
  const size_t n = s->count, m = s->units;
  npy_intp xd[3] = {(npy_intp)m, (npy_intp)k->table.states, (npy_intp)n};
  npy_intp pd[3] = {(npy_intp)m, (npy_intp)k->table.params, (npy_intp)n};
  npy_intp ld[2] = {(npy_intp)m, (npy_intp)n}, rd[1] = {(npy_intp)m};
  *x = new_array(3, xd, NPY_FLOAT64);
  *th = new_array(3, pd, NPY_FLOAT64);
  *load = new_array(2, ld, NPY_FLOAT64);
  *frac = new_array(2, ld, NPY_FLOAT64);
  *run = new_array(1, rd, NPY_BOOL);
  if (!*x || !*th || !*load || !*frac || !*run) {
    return -1;
  }
  double *xv = PyArray_DATA((PyArrayObject *)*x), *pv = PyArray_DATA((PyArrayObject *)*th);
  double *lv = PyArray_DATA((PyArrayObject *)*load), *fv = PyArray_DATA((PyArrayObject *)*frac);
  for (size_t u = 0; u < m; u++) {
    for (size_t d = 0; d < k->table.states; d++) {
      memcpy(xv + (u * k->table.states + d) * n, s->state[u][d], n * sizeof(double));
    }
    for (size_t d = 0; d < k->table.params; d++) {
      memcpy(pv + (u * k->table.params + d) * n, s->param[u][d], n * sizeof(double));
    }
    memcpy(lv + u * n, s->load[u], n * sizeof(double));
    memcpy(fv + u * n, s->fraction[u], n * sizeof(double));
    ((npy_bool *)PyArray_DATA((PyArrayObject *)*run))[u] = s->running[u] != 0;
  }
  PyArray_CLEARFLAGS((PyArrayObject *)*th, NPY_ARRAY_WRITEABLE);
  PyArray_CLEARFLAGS((PyArrayObject *)*load, NPY_ARRAY_WRITEABLE);
  PyArray_CLEARFLAGS((PyArrayObject *)*frac, NPY_ARRAY_WRITEABLE);
  PyArray_CLEARFLAGS((PyArrayObject *)*run, NPY_ARRAY_WRITEABLE);
  return 0;
}

static rc_status_t t_step(void *work, const rc_kind_block_t *const *blocks, rc_kind_step_t *s) {
  (void)work;
  ext_kind_t *k = owner(blocks[0]);
  rc_status_t st = RC_E_SOLVER;
  PyGILState_STATE g = PyGILState_Ensure();
  PyObject *x = NULL, *th = NULL, *load = NULL, *frac = NULL, *run = NULL, *keys = NULL, *r = NULL;
  if (k->error != NULL) {
    goto done;
  }
  if (step_arrays(k, s, &x, &th, &load, &frac, &run) != 0 ||
      (keys = group_keys(k, blocks, s->units)) == NULL) {
    record_exception(k, "step");
    goto done;
  }
  r = call(k, "step", "(OOOOOO)", x, th, load, frac, run, keys);
  const npy_intp dims[3] = {(npy_intp)s->units, (npy_intp)k->table.states, (npy_intp)s->count};
  PyArrayObject *a = float_result(k, "step", r, 3, dims, "states (units, states, particles)");
  if (a != NULL) { /* the states change only when every value is sound */
    const double *v = PyArray_DATA(a);
    for (size_t u = 0; u < s->units; u++) {
      for (size_t d = 0; d < k->table.states; d++) {
        memcpy(s->state[u][d], v + (u * k->table.states + d) * s->count,
               s->count * sizeof(double));
      }
    }
    Py_DECREF(a);
    st = RC_OK;
  }
done:
  Py_XDECREF(x);
  Py_XDECREF(th);
  Py_XDECREF(load);
  Py_XDECREF(frac);
  Py_XDECREF(run);
  Py_XDECREF(keys);
  Py_XDECREF(r);
  PyGILState_Release(g);
  return st;
}

/* point_step(x (states,), theta (params,), load, fraction, running, keys)
 * -> (states,); x unchanged after an error. */
static void t_point_step(const rc_kind_block_t *b, double *x, const double *theta, double load,
                         double fraction, int running) {
  ext_kind_t *k = owner(b);
  PyGILState_STATE g = PyGILState_Ensure();
  if (k->error == NULL) {
    npy_intp sd[1] = {(npy_intp)k->table.states}, pd[1] = {(npy_intp)k->table.params};
    PyObject *xs = new_array(1, sd, NPY_FLOAT64), *ts = new_array(1, pd, NPY_FLOAT64);
    PyObject *keys = unit_keys(k, b), *r = NULL;
    if (xs && ts && keys) {
      memcpy(PyArray_DATA((PyArrayObject *)xs), x, k->table.states * sizeof(double));
      memcpy(PyArray_DATA((PyArrayObject *)ts), theta, k->table.params * sizeof(double));
      PyArray_CLEARFLAGS((PyArrayObject *)ts, NPY_ARRAY_WRITEABLE);
      r = call(k, "point_step", "(OOddOO)", xs, ts, load, fraction,
               running ? Py_True : Py_False, keys);
    }
    PyArrayObject *a = float_result(k, "point_step", r, 1, sd, "states");
    if (a != NULL) {
      memcpy(x, PyArray_DATA(a), k->table.states * sizeof(double));
      Py_DECREF(a);
    }
    Py_XDECREF(xs);
    Py_XDECREF(ts);
    Py_XDECREF(keys);
    Py_XDECREF(r);
  }
  PyGILState_Release(g);
}

/* --- The KindTable type --- */

static void kind_dealloc(PyObject *self) {
  ext_kind_t *k = (ext_kind_t *)self;
  Py_XDECREF(k->py);
  Py_XDECREF(k->strings);
  Py_XDECREF(k->key_names);
  Py_XDECREF(k->error);
  Py_TYPE(self)->tp_free(self);
}

/* A C string kept alive by the table (`obj` a str). */
static const char *keep(ext_kind_t *k, PyObject *obj, const char *what) {
  if (!PyUnicode_Check(obj)) {
    PyErr_Format(PyExc_TypeError, "kind: %s must be a str", what);
    return NULL;
  }
  PyObject *b = PyUnicode_AsUTF8String(obj);
  if (b == NULL || PyList_Append(k->strings, b) != 0) {
    Py_XDECREF(b);
    return NULL;
  }
  Py_DECREF(b);
  return PyBytes_AS_STRING(b);
}

/* An index into the keys (a key's position), checked. */
static int key_index(const ext_kind_t *k, Py_ssize_t i, size_t *offset, const char *what) {
  if (i < 0 || (size_t)i >= k->table.keys) {
    PyErr_Format(ext_input_error, "kind: %s names no key", what);
    return -1;
  }
  *offset = KEY_OFFSET(i);
  return 0;
}

static int parse_keys(ext_kind_t *k, PyObject *keys) {
  const Py_ssize_t n = PySequence_Fast_GET_SIZE(keys);
  if (n > RC_KIND_MAX_KEYS) {
    PyErr_Format(ext_input_error, "kind: at most %d keys", RC_KIND_MAX_KEYS);
    return -1;
  }
  k->table.keys = (size_t)n;
  k->key_names = PyTuple_New(n);
  for (Py_ssize_t i = 0; k->key_names != NULL && i < n; i++) {
    PyObject *name, *unit, *meaning;
    int range, group_wide;
    double lo, hi, value;
    if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(keys, i), "UUUiddpd", &name, &unit, &meaning,
                          &range, &lo, &hi, &group_wide, &value)) {
      return -1;
    }
    if (range < RC_RANGE_NONNEG || range > RC_RANGE_SEA_FACTOR) {
      PyErr_SetString(ext_input_error, "kind: a key's range is not one of reconf's");
      return -1;
    }
    rc_kind_key_t *key = &k->key[i];
    key->name = keep(k, name, "a key's name");
    key->unit = keep(k, unit, "a key's unit");
    key->meaning = keep(k, meaning, "a key's meaning");
    if (!key->name || !key->unit || !key->meaning) {
      return -1;
    }
    key->range = (rc_range_t)range;
    key->lo = lo, key->hi = hi, key->group_wide = group_wide;
    key->offset = KEY_OFFSET(i), key->max_len = 1, key->count_offset = 0;
    rc_kind_set_value(&k->defaults, key->offset, value);
    PyTuple_SET_ITEM(k->key_names, i, Py_NewRef(name));
  }
  return k->key_names ? 0 : -1;
}

static int parse_states(ext_kind_t *k, PyObject *states) {
  const Py_ssize_t n = PySequence_Fast_GET_SIZE(states);
  if (n < 1 || n > RC_KIND_MAX_STATES) {
    PyErr_Format(ext_input_error, "kind: 1 to %d states", RC_KIND_MAX_STATES);
    return -1;
  }
  k->table.states = (size_t)n;
  for (Py_ssize_t i = 0; i < n; i++) {
    PyObject *label, *unit;
    Py_ssize_t initial, noise;
    int reading;
    if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(states, i), "UUnin", &label, &unit, &initial,
                          &reading, &noise)) {
      return -1;
    }
    rc_kind_state_t *s = &k->state[i];
    s->label = keep(k, label, "a state's label");
    s->unit = keep(k, unit, "a state's unit");
    if (!s->label || !s->unit || key_index(k, initial, &s->initial_offset, "a state's initial") ||
        reading < RC_READING_NONE || reading > RC_READING_LOG_NORMAL) {
      if (!PyErr_Occurred()) {
        PyErr_SetString(ext_input_error, "kind: a state's reading is not one of reconf's");
      }
      return -1;
    }
    s->reading = (rc_reading_t)reading;
    s->noise_offset = 0;
    if (reading != RC_READING_NONE && key_index(k, noise, &s->noise_offset, "a state's noise")) {
      return -1;
    }
  }
  return 0;
}

static int parse_params(ext_kind_t *k, PyObject *params) {
  const Py_ssize_t n = PySequence_Fast_GET_SIZE(params);
  if (n > RC_KIND_MAX_PARAMS) {
    PyErr_Format(ext_input_error, "kind: at most %d parameters", RC_KIND_MAX_PARAMS);
    return -1;
  }
  k->table.params = (size_t)n;
  for (Py_ssize_t i = 0; i < n; i++) {
    PyObject *label, *unit;
    Py_ssize_t mean, sd;
    if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(params, i), "UUnn", &label, &unit, &mean,
                          &sd)) {
      return -1;
    }
    rc_kind_param_t *p = &k->param[i];
    p->label = keep(k, label, "a parameter's label");
    p->unit = keep(k, unit, "a parameter's unit");
    if (!p->label || !p->unit || key_index(k, mean, &p->mean_offset, "a parameter's mean") ||
        key_index(k, sd, &p->sd_offset, "a parameter's sd")) {
      return -1;
    }
  }
  return 0;
}

/* KindTable(kind, name, summary, capacity_unit, delivers, keys, states,
 * params, rating, has_failed): reconf.Kind builds it from its class
 * attributes (keys: (name, unit, meaning, range, lo, hi, group_wide,
 * default) each; states: (label, unit, initial key index, reading, noise
 * key index); params: (label, unit, mean index, sd index); rating: a key
 * index). */
static int kind_init(PyObject *self, PyObject *args, PyObject *kwargs) {
  static char *keywords[] = {"kind",   "name",   "summary", "capacity_unit", "delivers", "keys",
                             "states", "params", "rating",  "has_failed",    NULL};
  ext_kind_t *k = (ext_kind_t *)self;
  PyObject *py, *name, *summary, *unit, *delivers, *keys, *states, *params;
  Py_ssize_t rating;
  int has_failed;
  if (k->py != NULL) {
    PyErr_SetString(PyExc_TypeError, "KindTable: already made");
    return -1;
  }
  if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OUUUUOOOnp:KindTable", keywords, &py, &name,
                                   &summary, &unit, &delivers, &keys, &states, &params, &rating,
                                   &has_failed)) {
    return -1;
  }
  k->py = Py_NewRef(py);
  k->strings = PyList_New(0);
  memset(&k->defaults, 0, sizeof k->defaults);
  ext_kind_t *self_ptr = k;
  memcpy(k->defaults.bytes, &self_ptr, sizeof self_ptr);
  rc_kind_t *t = &k->table;
  memset(t, 0, sizeof *t);
  PyObject *kf = PySequence_Fast(keys, "kind: keys must be a sequence");
  PyObject *sf = kf ? PySequence_Fast(states, "kind: states must be a sequence") : NULL;
  PyObject *pf = sf ? PySequence_Fast(params, "kind: params must be a sequence") : NULL;
  int rc = (k->strings && pf) ? 0 : -1;
  rc = rc ? rc : parse_keys(k, kf);
  rc = rc ? rc : parse_states(k, sf);
  rc = rc ? rc : parse_params(k, pf);
  rc = rc ? rc : key_index(k, rating, &k->rating_offset, "rating");
  Py_XDECREF(kf);
  Py_XDECREF(sf);
  Py_XDECREF(pf);
  if (rc != 0) {
    return -1;
  }
  t->name = keep(k, name, "name");
  t->summary = keep(k, summary, "summary");
  t->capacity_unit = keep(k, unit, "capacity_unit");
  t->delivers = keep(k, delivers, "delivers");
  if (!t->name || !t->summary || !t->capacity_unit || !t->delivers) {
    return -1;
  }
  t->block_bytes = KEY_OFFSET(t->keys) > OWNER_BYTES + sizeof(double)
                       ? KEY_OFFSET(t->keys)
                       : OWNER_BYTES + sizeof(double);
  t->state = k->state;
  t->param = t->params ? k->param : NULL;
  t->key = t->keys ? k->key : NULL;
  t->default_block = &k->defaults;
  t->check = t_check;
  t->rating = t_rating;
  t->capacity = t_capacity;
  t->capacity_add = t_capacity_add;
  t->failed = has_failed ? t_failed : NULL;
  t->running_set = has_failed ? t_running_set : NULL;
  t->wear_range = t_wear_range;
  t->new_capacity = t_new_capacity;
  t->worst_capacity = t_worst_capacity;
  t->step = t_step;
  t->point_step = t_point_step;
  const char *why = NULL;
  if (!rc_kind_valid(t, &why)) {
    PyErr_Format(ext_input_error, "kind '%s': %s", t->name, why);
    return -1;
  }
  return 0;
}

static PyObject *kind_get_name(PyObject *self, void *unused) {
  (void)unused;
  return PyUnicode_FromString(((ext_kind_t *)self)->table.name ? ((ext_kind_t *)self)->table.name
                                                               : "");
}

static PyObject *kind_get_kind(PyObject *self, void *unused) {
  (void)unused;
  PyObject *py = ((ext_kind_t *)self)->py;
  return Py_NewRef(py ? py : Py_None);
}

static PyGetSetDef kind_getset[] = {
    {"name", kind_get_name, NULL, "the kind's name", NULL},
    {"kind", kind_get_kind, NULL, "the reconf.Kind whose methods the table calls", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

PyTypeObject ext_kind_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "reconf.KindTable",
    .tp_basicsize = sizeof(ext_kind_t),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The C kind table of a reconf.Kind (made by Kind.table(); docs/python.md).",
    .tp_new = PyType_GenericNew,
    .tp_init = kind_init,
    .tp_dealloc = kind_dealloc,
    .tp_getset = kind_getset,
};

/* --- What the bindings use --- */

const rc_kind_t *ext_kind_table(PyObject *table) {
  ext_kind_t *k = (ext_kind_t *)table;
  return k->py ? &k->table : NULL;
}

void ext_kinds_reset(PyObject *kinds) {
  for (Py_ssize_t i = 0; kinds != NULL && i < PyTuple_GET_SIZE(kinds); i++) {
    ext_kind_t *k = (ext_kind_t *)PyTuple_GET_ITEM(kinds, i);
    Py_CLEAR(k->error);
    k->why[0] = '\0';
  }
}

int ext_kinds_raise(PyObject *kinds) {
  for (Py_ssize_t i = 0; kinds != NULL && i < PyTuple_GET_SIZE(kinds); i++) {
    ext_kind_t *k = (ext_kind_t *)PyTuple_GET_ITEM(kinds, i);
    if (k->error != NULL) {
      PyObject *err = k->error;
      k->error = NULL;
      PyErr_Clear(); /* the library's status said the same less well */
      PyErr_SetObject((PyObject *)Py_TYPE(err), err);
      Py_DECREF(err);
      return -1;
    }
  }
  return 0;
}
