/* reconf._reconf: the module itself. It defines the two exception classes,
 * the random generator type and the helpers for keyword arguments, and
 * registers every type and function of the other sources (scenario.c,
 * particles.c, planning.c, simulate.c, filter.c, kinds.c). */
#define RECONF_EXT_MODULE_C
#include "ext.h"

#include <stdint.h>

PyObject *ext_error;
PyObject *ext_input_error;

/* The enum's names, by value. */
static const char *const status_names[] = {
    "RC_OK",          "RC_E_INVALID_ARG", "RC_E_NO_MEMORY", "RC_E_CAPACITY",
    "RC_E_SIZE_MISMATCH", "RC_E_SOLVER",  "RC_E_PARSE",     "RC_E_UNKNOWN_KEY",
    "RC_E_NOT_FOUND", "RC_E_STATE",       "RC_E_DEADLINE",  "RC_E_CANCELLED",
};

static int is_input_status(rc_status_t st) {
  return st == RC_E_INVALID_ARG || st == RC_E_PARSE || st == RC_E_UNKNOWN_KEY ||
         st == RC_E_NOT_FOUND || st == RC_E_SIZE_MISMATCH;
}

static PyObject *raise_as(PyObject *type, rc_status_t st, const char *what, const char *detail) {
  const size_t known = sizeof status_names / sizeof status_names[0];
  const char *name = (size_t)st < known ? status_names[st] : "RC_E_UNKNOWN";
  PyObject *message = PyUnicode_FromFormat("%s: %s", what,
                                           detail && detail[0] ? detail : rc_strerror(st));
  PyObject *exc = message ? PyObject_CallOneArg(type, message) : NULL;
  Py_XDECREF(message);
  if (exc == NULL) {
    return NULL;
  }
  PyObject *status = PyUnicode_FromString(name);
  PyObject *code = PyLong_FromLong((long)st);
  if (status && code && PyObject_SetAttrString(exc, "status", status) == 0 &&
      PyObject_SetAttrString(exc, "code", code) == 0) {
    PyErr_SetObject(type, exc);
  }
  Py_XDECREF(status);
  Py_XDECREF(code);
  Py_DECREF(exc);
  return NULL;
}

PyObject *ext_raise(rc_status_t st, const char *what, const char *detail) {
  return raise_as(is_input_status(st) ? ext_input_error : ext_error, st, what, detail);
}

PyObject *ext_raise_input(rc_status_t st, const char *what, const char *detail) {
  return raise_as(ext_input_error, st, what, detail);
}

/* --- Rng --- */

int ext_seed_arg(PyObject *arg, uint64_t *seed) {
  if (!PyLong_Check(arg) || PyBool_Check(arg)) {
    PyErr_SetString(PyExc_TypeError, "a seed is an int from 0 to 2**64 - 1");
    return -1;
  }
  const unsigned long long v = PyLong_AsUnsignedLongLong(arg);
  if (v == (unsigned long long)-1 && PyErr_Occurred()) {
    PyErr_Clear();
    return ext_raise(RC_E_INVALID_ARG, "seed", "must be an int from 0 to 2**64 - 1"), -1;
  }
  *seed = (uint64_t)v;
  return 0;
}

int ext_rng_arg(PyObject *arg, rc_rng_t *local, rc_rng_t **out) {
  if (arg != NULL && PyObject_TypeCheck(arg, &ext_rng_type)) {
    *out = &((ext_rng_t *)arg)->rng;
    return 0;
  }
  uint64_t seed = 1;
  if (arg != NULL && ext_seed_arg(arg, &seed) != 0) {
    return -1;
  }
  rc_rng_seed(local, seed);
  *out = local;
  return 0;
}

int ext_particle_set_arg(PyObject *arg, rc_particle_set_t *out) {
  const char *name = arg == NULL   ? rc_particle_set_name(RC_DEFAULT_PARTICLE_SET)
                     : PyUnicode_Check(arg) ? PyUnicode_AsUTF8(arg) : NULL;
  if (rc_particle_set_parse(name, out) != RC_OK) {
    PyErr_Clear();
    ext_raise(RC_E_INVALID_ARG, "particle_set", "must be 'random' or 'sobol'");
    return -1;
  }
  return 0;
}

static int rng_init(PyObject *self, PyObject *args, PyObject *kwargs) {
  static char *keywords[] = {"seed", NULL};
  PyObject *seed_obj;
  uint64_t seed;
  if (!PyArg_ParseTupleAndKeywords(args, kwargs, "O:Rng", keywords, &seed_obj) ||
      ext_seed_arg(seed_obj, &seed) != 0) {
    return -1;
  }
  rc_rng_seed(&((ext_rng_t *)self)->rng, seed);
  return 0;
}

static PyObject *rng_uniform(PyObject *self, PyObject *unused) {
  (void)unused;
  return PyFloat_FromDouble(rc_rng_uniform(&((ext_rng_t *)self)->rng));
}

static PyObject *rng_normal(PyObject *self, PyObject *args, PyObject *kwargs) {
  static char *keywords[] = {"mean", "sd", NULL};
  double mean = 0.0, sd = 1.0;
  if (!PyArg_ParseTupleAndKeywords(args, kwargs, "|dd:normal", keywords, &mean, &sd)) {
    return NULL;
  }
  return PyFloat_FromDouble(rc_rng_normal(&((ext_rng_t *)self)->rng, mean, sd));
}

static PyObject *rng_split(PyObject *self, PyObject *unused) {
  (void)unused;
  ext_rng_t *child = PyObject_New(ext_rng_t, &ext_rng_type);
  if (child != NULL) {
    rc_rng_split(&((ext_rng_t *)self)->rng, &child->rng);
  }
  return (PyObject *)child;
}

static PyMethodDef rng_methods[] = {
    {"uniform", rng_uniform, METH_NOARGS, "A uniform draw in [0, 1)."},
    {"normal", (PyCFunction)(void (*)(void))rng_normal, METH_VARARGS | METH_KEYWORDS,
     "normal(mean=0.0, sd=1.0): a normal draw."},
    {"split", rng_split, METH_NOARGS, "An independent generator derived from this one."},
    {NULL, NULL, 0, NULL},
};

PyTypeObject ext_rng_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "reconf.Rng",
    .tp_basicsize = sizeof(ext_rng_t),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Rng(seed): the library's seeded generator (xoshiro256**). Pass it where an\n"
              "`rng` is asked for to continue one stream over several calls; an int seed\n"
              "there starts a fresh generator with that seed.",
    .tp_new = PyType_GenericNew,
    .tp_init = rng_init,
    .tp_methods = rng_methods,
};

/* --- Keyword arguments --- */

PyObject *ext_pop(PyObject *kwargs, const char *key) {
  if (kwargs == NULL) {
    return NULL;
  }
  PyObject *value = PyDict_GetItemString(kwargs, key); /* borrowed */
  if (value == NULL) {
    return NULL;
  }
  Py_INCREF(value);
  PyDict_DelItemString(kwargs, key);
  return value;
}

int ext_unexpected_kwargs(const char *function, PyObject *kwargs) {
  Py_ssize_t pos = 0;
  PyObject *key, *value;
  if (kwargs != NULL && PyDict_Next(kwargs, &pos, &key, &value)) {
    PyErr_Format(PyExc_TypeError, "%s() got an unexpected keyword argument '%S'", function, key);
    return 1;
  }
  return 0;
}

/* --- The module --- */

static PyMethodDef module_methods[] = {
    {"plan", (PyCFunction)(void (*)(void))ext_plan, METH_VARARGS | METH_KEYWORDS,
     "plan(scenario, particles, *, step=0, previous=None, rng=1, threads=1,\n"
     "     memory_mib=64.0, rollout_integrator='cvode', rk4_substeps=4, **settings)\n"
     "MCTSUP from a particle set; returns a dict (see reconf.plan)."},
    {"planner_defaults", (PyCFunction)(void (*)(void))ext_planner_defaults,
     METH_VARARGS | METH_KEYWORDS,
     "planner_defaults(particles=100): the library's planner settings as a dict."},
    {"simulate", (PyCFunction)(void (*)(void))ext_simulate, METH_VARARGS | METH_KEYWORDS,
     "simulate(scenario, *, policy='standard', monitor='pf', particles=100, seed=1, ...)\n"
     "A closed-loop mission like reconf-sim's; returns a dict (see reconf.simulate)."},
    {"monitor_defaults", ext_monitor_defaults, METH_NOARGS,
     "monitor_defaults(): the library's monitor settings as a dict."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, .m_name = "reconf._reconf",
    .m_doc = "The reconf C library (MCTSUP planner, models, particle filter) for Python.",
    .m_size = -1, .m_methods = module_methods,
};

static int add_type(PyObject *module, PyTypeObject *type, const char *name) {
  if (PyType_Ready(type) < 0) {
    return -1;
  }
  Py_INCREF(type);
  if (PyModule_AddObject(module, name, (PyObject *)type) < 0) {
    Py_DECREF(type);
    return -1;
  }
  return 0;
}

static int add_exceptions(PyObject *module) {
  ext_error = PyErr_NewExceptionWithDoc(
      "reconf.Error",
      "A failure of the reconf library while running (solver, memory); the message is the\n"
      "library's. Attributes: status (\"RC_E_SOLVER\"), code (its value).",
      PyExc_RuntimeError, NULL);
  PyObject *bases = ext_error ? PyTuple_Pack(2, ext_error, PyExc_ValueError) : NULL;
  ext_input_error = bases ? PyErr_NewExceptionWithDoc(
                                "reconf.InputError",
                                "Input the reconf library refused (a scenario, an array, a "
                                "setting); also a ValueError.",
                                bases, NULL)
                          : NULL;
  Py_XDECREF(bases);
  ext_kind_error = ext_input_error ? PyErr_NewExceptionWithDoc(
                                         "reconf.KindError",
                                         "A kind written in Python failed (an exception, a result "
                                         "of the wrong shape or dtype, a NaN):\nthe message names "
                                         "the kind and the call. Attributes: kind, call; the\n"
                                         "user's exception, if any, is its __cause__.",
                                         ext_error, NULL)
                                   : NULL;
  if (ext_kind_error == NULL) {
    return -1;
  }
  Py_INCREF(ext_error);
  Py_INCREF(ext_input_error);
  Py_INCREF(ext_kind_error);
  return PyModule_AddObject(module, "Error", ext_error) < 0 ||
                 PyModule_AddObject(module, "InputError", ext_input_error) < 0 ||
                 PyModule_AddObject(module, "KindError", ext_kind_error) < 0
             ? -1
             : 0;
}

static int add_constants(PyObject *module) {
  return PyModule_AddStringConstant(module, "__version__", RECONF_VERSION) < 0 ||
                 PyModule_AddObject(module, "TRUTH_STREAM",
                                    PyLong_FromUnsignedLongLong(RC_SIM_TRUTH_STREAM)) < 0 ||
                 PyModule_AddObject(module, "MONITOR_STREAM",
                                    PyLong_FromUnsignedLongLong(RC_SIM_MONITOR_STREAM)) < 0 ||
                 PyModule_AddIntConstant(module, "MAX_PARTICLES", RC_MAX_PARTICLES) < 0 ||
                 PyModule_AddIntConstant(module, "MAX_STEPS", RC_MAX_STEPS) < 0 ||
                 PyModule_AddIntConstant(module, "MAX_THREADS", RC_MAX_THREADS) < 0
             ? -1
             : 0;
}

PyMODINIT_FUNC PyInit__reconf(void) {
  import_array();
  if (!ext_settings_agree()) {
    PyErr_SetString(PyExc_ImportError, "reconf: setting names out of step with the library");
    return NULL;
  }
  PyObject *module = PyModule_Create(&module_def);
  if (module == NULL) {
    return NULL;
  }
  if (add_exceptions(module) < 0 || add_constants(module) < 0 ||
      add_type(module, &ext_rng_type, "Rng") < 0 ||
      add_type(module, &ext_scenario_type, "Scenario") < 0 ||
      add_type(module, &ext_particles_type, "Particles") < 0 ||
      add_type(module, &ext_filter_type, "Filter") < 0 ||
      add_type(module, &ext_kind_type, "KindTable") < 0) {
    Py_DECREF(module);
    return NULL;
  }
  return module;
}
