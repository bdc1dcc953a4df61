/* reconf.Filter: the particle filter of reconf/monitor.h over a particle
 * set, stepped by the caller with each step's configuration and reading; its
 * random draws come from its own generator (an Rng, or one seeded at
 * creation). */
#include "ext.h"

#include <string.h>

typedef struct {
  PyObject_HEAD
  PyObject *scenario; /* the Scenario: its mission gives each step's demand */
  PyObject *rng;      /* an Rng */
  rc_powerchain_t *pc;
  rc_filter_t *filter;
  ext_set_t set;      /* the estimate */
  size_t steps;
  int busy;           /* a step runs without the GIL: the filter is not to be touched */
} ext_filter_t;

static void filter_release(ext_filter_t *f) {
  rc_filter_destroy(f->filter);
  rc_powerchain_destroy(f->pc);
  ext_set_free(&f->set);
  f->filter = NULL;
  f->pc = NULL;
  Py_CLEAR(f->scenario);
  Py_CLEAR(f->rng);
}

static void filter_dealloc(PyObject *self) {
  filter_release((ext_filter_t *)self);
  Py_TYPE(self)->tp_free(self);
}

/* The rng argument as an Rng object (an int seeds a new one). */
static PyObject *rng_object(PyObject *arg) {
  if (arg != NULL && PyObject_TypeCheck(arg, &ext_rng_type)) {
    return Py_NewRef(arg);
  }
  uint64_t seed = 1;
  if (arg != NULL && ext_seed_arg(arg, &seed) != 0) {
    return NULL;
  }
  ext_rng_t *r = PyObject_New(ext_rng_t, &ext_rng_type);
  if (r != NULL) {
    rc_rng_seed(&r->rng, seed);
  }
  return (PyObject *)r;
}

static int filter_init(PyObject *self, PyObject *args, PyObject *kwargs) {
  ext_filter_t *f = (ext_filter_t *)self;
  PyObject *sc_obj, *particles;
  if (!PyArg_ParseTuple(args, "OO:Filter", &sc_obj, &particles)) {
    return -1;
  }
  if (f->busy) {
    ext_raise(RC_E_STATE, "Filter", "a step is running in another thread");
    return -1;
  }
  filter_release(f);
  ext_scenario_t *sc = ext_scenario_arg(sc_obj);
  PyObject *kw = kwargs ? PyDict_Copy(kwargs) : PyDict_New();
  PyObject *rng_arg = ext_pop(kw, "rng");
  rc_monitor_params_t mp;
  int rc = -1;
  if (sc == NULL || kw == NULL || ext_monitor_params(kw, &mp) != 0 ||
      ext_unexpected_kwargs("Filter", kw) || (f->rng = rng_object(rng_arg)) == NULL ||
      ext_set_from_arg(&sc->scenario->system, particles, &f->set) != 0) {
    goto done;
  }
  const rc_system_t *sys = &sc->scenario->system;
  f->pc = rc_powerchain_create(sys, f->set.set.count);
  f->filter = f->pc ? rc_filter_create(&mp, sys, f->pc, f->set.set.count) : NULL;
  rc_status_t st = f->filter ? rc_filter_start(f->filter, &f->set.set) : RC_E_NO_MEMORY;
  if (st != RC_OK) {
    ext_raise(st, "Filter", NULL);
    goto done;
  }
  f->scenario = Py_NewRef(sc_obj);
  rc = 0;
done:
  Py_XDECREF(rng_arg);
  Py_XDECREF(kw);
  return rc;
}

/* The filter, when it can be used now (under the GIL). */
static ext_filter_t *started(PyObject *self) {
  ext_filter_t *f = (ext_filter_t *)self;
  if (f->filter == NULL || f->busy) {
    ext_raise(RC_E_STATE, "Filter", f->busy ? "a step is running in another thread"
                                            : "not initialised");
    return NULL;
  }
  return f;
}

int ext_reading_arg(const rc_system_t *sys, PyObject *arg, double *reading) {
  PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(arg, NPY_FLOAT64, 1, 1,
                                                      NPY_ARRAY_C_CONTIGUOUS);
  if (a == NULL || (size_t)PyArray_DIM(a, 0) != sys->state_dim) {
    Py_XDECREF(a);
    PyErr_Clear();
    char detail[80];
    snprintf(detail, sizeof detail, "must be a 1-D array of %zu numbers, one per state dimension",
             sys->state_dim);
    ext_raise(RC_E_SIZE_MISMATCH, "reading", detail);
    return -1;
  }
  memcpy(reading, PyArray_DATA(a), sys->state_dim * sizeof(double));
  Py_DECREF(a);
  return 0;
}

static PyObject *filter_step(PyObject *self, PyObject *args, PyObject *kwargs) {
  static char *keywords[] = {"configuration", "step", "reading", NULL};
  ext_filter_t *f = started(self);
  PyObject *config_obj, *step_obj, *reading_obj;
  if (f == NULL || !PyArg_ParseTupleAndKeywords(args, kwargs, "OOO:step", keywords, &config_obj,
                                                &step_obj, &reading_obj)) {
    return NULL;
  }
  ext_scenario_t *sc = (ext_scenario_t *)f->scenario;
  const rc_system_t *sys = &sc->scenario->system;
  double reading[RC_MAX_STATE_DIM];
  int c;
  size_t step;
  if (ext_configuration_arg(sys, config_obj, 0, &c) != 0 ||
      ext_step_arg(&sc->mission, step_obj, &step) != 0 || ext_reading_arg(sys, reading_obj, reading)) {
    return NULL;
  }
  /* As in plan(): the draws come from a copy of the generator while the GIL
   * is released, and the filter is marked busy. */
  rc_status_t st;
  rc_rng_t *rng = &((ext_rng_t *)f->rng)->rng, work = *rng;
  f->busy = 1;
  EXT_KINDS_RESET(sc);
  Py_BEGIN_ALLOW_THREADS;
  st = rc_filter_step(f->filter, &f->set.set, c, &sc->mission.demand[step], reading, &work);
  Py_END_ALLOW_THREADS;
  f->busy = 0;
  *rng = work;
  if (EXT_KINDS_RAISE(sc) != 0) {
    return NULL;
  }
  if (st != RC_OK) {
    return ext_raise(st, "Filter.step",
                     st == RC_E_INVALID_ARG ? "a reading that is not finite, or an eccentricity "
                                              "reading not above 0 (the estimate is unchanged)"
                                            : NULL);
  }
  f->steps++;
  Py_RETURN_NONE;
}

static PyObject *get_particles(PyObject *self, void *unused) {
  (void)unused;
  ext_filter_t *f = started(self);
  return f ? ext_particles_from_set(&f->set.set) : NULL;
}

static PyObject *get_counts(PyObject *self, void *unused) {
  (void)unused;
  ext_filter_t *f = started(self);
  size_t resamplings, accepted, proposed;
  if (f == NULL) {
    return NULL;
  }
  rc_filter_counts(f->filter, &resamplings, &accepted, &proposed);
  return Py_BuildValue("{snsnsn}", "resamplings", (Py_ssize_t)resamplings, "accepted",
                       (Py_ssize_t)accepted, "proposed", (Py_ssize_t)proposed);
}

static PyObject *get_steps(PyObject *self, void *unused) {
  (void)unused;
  return PyLong_FromSize_t(((ext_filter_t *)self)->steps);
}

static PyMethodDef filter_methods[] = {
    {"step", (PyCFunction)(void (*)(void))filter_step, METH_VARARGS | METH_KEYWORDS,
     "step(configuration, step, reading): propagate the estimate through mission step `step`\n"
     "(0-based) under the configuration, and update it with the reading taken at its end\n"
     "(one value per state dimension; rc_filter_step)."},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef filter_getset[] = {
    {"particles", get_particles, NULL, "the estimate (a copy), equally weighted", NULL},
    {"counts", get_counts, NULL, "resamplings, accepted and proposed moves so far", NULL},
    {"steps", get_steps, NULL, "steps taken", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

PyTypeObject ext_filter_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "reconf.Filter",
    .tp_basicsize = sizeof(ext_filter_t),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Filter(scenario, particles, *, rng=1, **monitor): the particle filter\n"
              "(docs/monitor.md) starting from `particles` (the prior set at step 0).\n"
              "Monitor settings as in monitor_defaults().",
    .tp_new = PyType_GenericNew,
    .tp_init = filter_init,
    .tp_dealloc = filter_dealloc,
    .tp_methods = filter_methods,
    .tp_getset = filter_getset,
};
