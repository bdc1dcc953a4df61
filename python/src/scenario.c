/* reconf.Scenario: a scenario (vessel, mission, system) parsed by the
 * library, with its mission built, and what can be asked of it one step at a
 * time: its configurations, prior samples, a transition of a particle set,
 * the step risk, which particles are short, and a noisy reading of a true
 * vehicle. */
#include "ext.h"

#include <string.h>

static void scenario_dealloc(PyObject *self) {
  ext_scenario_t *s = (ext_scenario_t *)self;
  PyMem_Free(s->scenario);
  Py_XDECREF(s->path);
  Py_XDECREF(s->kinds);
  Py_TYPE(self)->tp_free(self);
}

/* "path:line: [section] key: message", the applications' format. */
static void raise_parse_error(rc_status_t st, PyObject *path, const rc_scenario_error_t *err) {
  char where[160] = "";
  if (err->line > 0) {
    snprintf(where, sizeof where, ":%d", err->line);
  }
  if (err->section[0] || err->key[0]) {
    const size_t len = strlen(where);
    snprintf(where + len, sizeof where - len, ": [%s]%s%s", err->section, err->key[0] ? " " : "",
             err->key);
  }
  PyObject *what = PyUnicode_FromFormat("%U%s", path, where);
  if (what != NULL) {
    ext_raise(st, PyUnicode_AsUTF8(what), err->message);
    Py_DECREF(what);
  }
}

/* The KindTables of a `kinds` argument (None, or a sequence of KindTable
 * or of objects whose table() makes one: reconf.Kind), as a tuple, and the
 * registry of the built-in kinds and them. NULL with an exception set. */
static PyObject *kinds_arg(PyObject *arg, rc_kinds_t *registry) {
  rc_kinds_builtin(registry);
  PyObject *seq = arg == Py_None ? PyTuple_New(0)
                                 : PySequence_Fast(arg, "Scenario: kinds must be a sequence of "
                                                        "reconf.Kind");
  const Py_ssize_t n = seq ? PySequence_Fast_GET_SIZE(seq) : 0;
  PyObject *tables = seq ? PyTuple_New(n) : NULL;
  for (Py_ssize_t i = 0; tables != NULL && i < n; i++) {
    PyObject *item = PySequence_Fast_GET_ITEM(seq, i);
    PyObject *t = PyObject_TypeCheck(item, &ext_kind_type) ? Py_NewRef(item)
                  : PyObject_HasAttrString(item, "table") ? PyObject_CallMethod(item, "table", NULL)
                                                          : Py_NewRef(Py_None);
    if (t != NULL && (!PyObject_TypeCheck(t, &ext_kind_type) || ext_kind_table(t) == NULL)) {
      PyErr_SetString(PyExc_TypeError, "Scenario: kinds must be reconf.Kind objects");
      Py_CLEAR(t);
    }
    if (t == NULL) {
      Py_CLEAR(tables);
      break;
    }
    PyTuple_SET_ITEM(tables, i, t);
    const char *why = NULL;
    const rc_kind_t *kind = ext_kind_table(t);
    const rc_status_t st = rc_kinds_add(registry, kind, &why);
    if (st != RC_OK) {
      PyObject *what = PyUnicode_FromFormat("kind '%s'", kind->name);
      ext_raise(st, what ? PyUnicode_AsUTF8(what) : "kind", why);
      Py_XDECREF(what);
      Py_CLEAR(tables);
    }
  }
  Py_XDECREF(seq);
  return tables;
}

static int scenario_init(PyObject *self, PyObject *args, PyObject *kwargs) {
  static char *keywords[] = {"text", "path", "kinds", NULL};
  ext_scenario_t *s = (ext_scenario_t *)self;
  PyObject *text = Py_None, *path = NULL, *kinds_obj = Py_None;
  if (!PyArg_ParseTupleAndKeywords(args, kwargs, "|O$UO:Scenario", keywords, &text, &path,
                                   &kinds_obj)) {
    return -1;
  }
  rc_kinds_t registry;
  PyObject *tables = kinds_arg(kinds_obj, &registry);
  if (tables == NULL) {
    return -1;
  }
  Py_XSETREF(s->kinds, tables);
  if (text != Py_None && !PyUnicode_Check(text)) {
    PyErr_SetString(PyExc_TypeError, "Scenario(text): text must be a str or None");
    return -1;
  }
  rc_scenario_t *sc = PyMem_Malloc(sizeof *sc);
  path = path ? Py_NewRef(path)
              : PyUnicode_FromString(text == Py_None ? "<reference>" : "<text>");
  if (sc == NULL || path == NULL) {
    PyMem_Free(sc);
    Py_XDECREF(path);
    return sc == NULL ? (PyErr_NoMemory(), -1) : -1;
  }
  rc_scenario_default(sc);
  Py_XSETREF(s->path, path);
  PyMem_Free(s->scenario);
  s->scenario = sc;
  if (text != Py_None) {
    Py_ssize_t len = 0;
    const char *utf8 = PyUnicode_AsUTF8AndSize(text, &len);
    if (utf8 == NULL) {
      return -1;
    }
    if ((size_t)len > EXT_MAX_SCENARIO_BYTES || strlen(utf8) != (size_t)len) {
      ext_raise(RC_E_PARSE, PyUnicode_AsUTF8(s->path),
                (size_t)len > EXT_MAX_SCENARIO_BYTES ? "scenario text too large (1 MiB at most)"
                                                     : "scenario text contains NUL characters");
      return -1;
    }
    rc_scenario_error_t err;
    ext_kinds_reset(tables);
    rc_status_t st = rc_scenario_parse_kinds(sc, utf8, &registry, &err);
    if (st != RC_OK) {
      raise_parse_error(st, s->path, &err);
    }
    if (ext_kinds_raise(tables) != 0 || st != RC_OK) {
      return -1;
    }
  }
  if (rc_scenario_mission(sc, &s->mission) != RC_OK) {
    ext_raise(RC_E_INVALID_ARG, PyUnicode_AsUTF8(s->path), "the scenario's mission cannot be built");
    return -1;
  }
  return 0;
}

ext_scenario_t *ext_scenario_arg(PyObject *arg) {
  if (!PyObject_TypeCheck(arg, &ext_scenario_type) || ((ext_scenario_t *)arg)->scenario == NULL) {
    PyErr_SetString(PyExc_TypeError, "expected a reconf.Scenario");
    return NULL;
  }
  return (ext_scenario_t *)arg;
}

/* The value of an integer argument (an int, a numpy integer: anything with
 * __index__ but a bool), or -2 (no exception) for anything else. */
static long index_value(PyObject *arg) {
  if (PyBool_Check(arg) || !PyIndex_Check(arg)) {
    return -2;
  }
  PyObject *i = PyNumber_Index(arg);
  long v = i ? PyLong_AsLong(i) : -2;
  Py_XDECREF(i);
  if (PyErr_Occurred()) {
    PyErr_Clear();
    v = -2;
  }
  return v;
}

int ext_configuration_arg(const rc_system_t *sys, PyObject *arg, int allow_none, int *out) {
  if (allow_none && arg == Py_None) {
    *out = -1;
    return 0;
  }
  if (PyUnicode_Check(arg)) {
    int index = -1;
    rc_status_t st = rc_system_configuration_parse(sys, PyUnicode_AsUTF8(arg), &index);
    if (st != RC_OK) {
      PyObject *what = PyUnicode_FromFormat("configuration '%U'", arg);
      ext_raise(st, what ? PyUnicode_AsUTF8(what) : "configuration",
                st == RC_E_NOT_FOUND ? "not in the system's list" : "no such configuration");
      Py_XDECREF(what);
      return -1;
    }
    *out = index;
    return 0;
  }
  const long v = index_value(arg);
  if (v < 0 || (size_t)v >= sys->configurations) {
    char detail[96];
    snprintf(detail, sizeof detail, "a name or an index 0..%zu%s expected",
             sys->configurations - 1, allow_none ? " (or None)" : "");
    ext_raise(RC_E_INVALID_ARG, "configuration", detail);
    return -1;
  }
  *out = (int)v;
  return 0;
}

int ext_step_arg(const rc_mission_t *mission, PyObject *arg, size_t *out) {
  const long v = index_value(arg);
  if (v < 0 || (size_t)v >= mission->steps) {
    char detail[80];
    snprintf(detail, sizeof detail, "a 0-based mission step 0..%zu expected", mission->steps - 1);
    ext_raise(RC_E_INVALID_ARG, "step", detail);
    return -1;
  }
  *out = (size_t)v;
  return 0;
}

/* --- Properties --- */

#define SCENARIO(self) (((ext_scenario_t *)(self))->scenario)
#define SYSTEM(self) (&SCENARIO(self)->system)
#define MISSION(self) (&((ext_scenario_t *)(self))->mission)

static PyObject *vector(size_t n, const double *v, size_t stride) {
  npy_intp dims[1] = {(npy_intp)n};
  PyObject *a = PyArray_SimpleNew(1, dims, NPY_FLOAT64);
  for (size_t i = 0; a != NULL && i < n; i++) {
    ((double *)PyArray_DATA((PyArrayObject *)a))[i] = *(const double *)((const char *)v + i * stride);
  }
  return a;
}

static PyObject *get_path(PyObject *self, void *unused) {
  (void)unused;
  return Py_NewRef(((ext_scenario_t *)self)->path);
}

static PyObject *get_steps(PyObject *self, void *unused) {
  (void)unused;
  return PyLong_FromSize_t(MISSION(self)->steps);
}

static PyObject *get_speed(PyObject *self, void *unused) {
  (void)unused;
  return vector(MISSION(self)->steps, MISSION(self)->speed_mps, sizeof(double));
}

static PyObject *get_power(PyObject *self, void *unused) {
  (void)unused;
  return vector(MISSION(self)->steps, &MISSION(self)->demand[0].stage[0],
                sizeof(rc_demand_t));
}

static PyObject *get_demand(PyObject *self, void *unused) {
  (void)unused;
  return vector(MISSION(self)->steps, &MISSION(self)->demand[0].stage[1],
                sizeof(rc_demand_t));
}

/* A tuple of the `n` strings that name(sys, i, buf, size) gives. */
typedef const char *(*name_fn)(const rc_system_t *sys, size_t i, char *buf, size_t size);

static PyObject *name_tuple(const rc_system_t *sys, size_t n, name_fn name) {
  PyObject *t = PyTuple_New((Py_ssize_t)n);
  for (size_t i = 0; t != NULL && i < n; i++) {
    char buf[RC_CONFIGURATION_NAME_MAX];
    PyObject *s = PyUnicode_FromString(name(sys, i, buf, sizeof buf));
    if (s == NULL) {
      Py_CLEAR(t);
      break;
    }
    PyTuple_SET_ITEM(t, (Py_ssize_t)i, s);
  }
  return t;
}

static const char *configuration_name(const rc_system_t *sys, size_t c, char *buf, size_t size) {
  return rc_system_configuration_name(sys, c, buf, size);
}

static const char *unit_name(const rc_system_t *sys, size_t u, char *buf, size_t size) {
  (void)buf, (void)size;
  return sys->unit[u].name;
}

static const char *state_label(const rc_system_t *sys, size_t d, char *buf, size_t size) {
  return rc_system_dim_label(sys, 1, d, buf, size);
}

static const char *param_label(const rc_system_t *sys, size_t d, char *buf, size_t size) {
  return rc_system_dim_label(sys, 0, d, buf, size);
}

static PyObject *get_configurations(PyObject *self, void *unused) {
  (void)unused;
  return name_tuple(SYSTEM(self), SYSTEM(self)->configurations, configuration_name);
}

static PyObject *get_standard(PyObject *self, void *unused) {
  (void)unused;
  const int c = rc_system_standard(SYSTEM(self));
  return c < 0 ? Py_NewRef(Py_None) : PyLong_FromLong(c);
}

static PyObject *get_units(PyObject *self, void *unused) {
  (void)unused;
  return name_tuple(SYSTEM(self), SYSTEM(self)->units, unit_name);
}

static PyObject *get_groups(PyObject *self, void *unused) {
  (void)unused;
  const rc_system_t *sys = SYSTEM(self);
  PyObject *t = PyTuple_New((Py_ssize_t)sys->groups);
  for (size_t g = 0; t != NULL && g < sys->groups; g++) {
    const rc_group_t *group = &sys->group[g];
    PyObject *units = PyTuple_New((Py_ssize_t)group->units);
    for (size_t k = 0; units != NULL && k < group->units; k++) {
      PyTuple_SET_ITEM(units, (Py_ssize_t)k,
                       PyUnicode_FromString(sys->unit[group->first_unit + k].name));
    }
    PyObject *entry = units ? Py_BuildValue("(ssN)", group->name,
                                            group->kind->name, units)
                            : NULL;
    if (entry == NULL) {
      Py_CLEAR(t);
      break;
    }
    PyTuple_SET_ITEM(t, (Py_ssize_t)g, entry);
  }
  return t;
}

static PyObject *get_state_labels(PyObject *self, void *unused) {
  (void)unused;
  return name_tuple(SYSTEM(self), SYSTEM(self)->state_dim, state_label);
}

static PyObject *get_param_labels(PyObject *self, void *unused) {
  (void)unused;
  return name_tuple(SYSTEM(self), SYSTEM(self)->param_dim, param_label);
}

/* Per state dimension, None or (new, failed): the kind's wear range
 * (kind.h), e.g. a motor's initial and failure eccentricity; None for a
 * dimension that is not a measure of wear. A live view draws the failure
 * level from it. */
static PyObject *get_wear_ranges(PyObject *self, void *unused) {
  (void)unused;
  const rc_system_t *sys = SYSTEM(self);
  PyObject *t = PyTuple_New((Py_ssize_t)sys->state_dim);
  for (size_t u = 0; t != NULL && u < sys->units; u++) {
    const rc_kind_t *kind = rc_system_unit_kind(sys, u);
    for (size_t k = 0; k < kind->states; k++) {
      double fresh = 0.0, failed = 1.0;
      const int wears = kind->wear_range != NULL &&
                        kind->wear_range(&sys->unit[u].model, k, &fresh, &failed);
      PyObject *entry = wears ? Py_BuildValue("(dd)", fresh, failed) : Py_NewRef(Py_None);
      if (entry == NULL) {
        Py_CLEAR(t);
        break;
      }
      PyTuple_SET_ITEM(t, (Py_ssize_t)(sys->unit[u].state_dim + k), entry);
    }
  }
  if (t != NULL && PyErr_Occurred()) {
    Py_CLEAR(t); /* a kind written in Python failed in wear_range */
  }
  return t;
}

static PyObject *get_fingerprint(PyObject *self, void *unused) {
  (void)unused;
  return PyLong_FromUnsignedLongLong(rc_system_fingerprint(SYSTEM(self)));
}

static PyGetSetDef scenario_getset[] = {
    {"path", get_path, NULL, "where the scenario came from", NULL},
    {"steps", get_steps, NULL, "mission steps", NULL},
    {"speed_mps", get_speed, NULL, "required speed per step, m/s", NULL},
    {"motor_power_kw", get_power, NULL, "propulsion power P per step, kW", NULL},
    {"electrical_demand_kw", get_demand, NULL, "D_t per step, kW", NULL},
    {"configurations", get_configurations, NULL, "configuration names, in list order", NULL},
    {"standard", get_standard, NULL, "index of the all-units configuration, or None", NULL},
    {"units", get_units, NULL, "unit names, in unit order (= state dimensions)", NULL},
    {"groups", get_groups, NULL, "(name, kind, unit names) per group", NULL},
    {"state_labels", get_state_labels, NULL, "what each state dimension holds", NULL},
    {"param_labels", get_param_labels, NULL, "what each parameter dimension holds", NULL},
    {"wear_ranges", get_wear_ranges, NULL, "None or (new, failed) per state dimension", NULL},
    {"fingerprint", get_fingerprint, NULL, "rc_system_fingerprint (64-bit)", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

/* --- Methods --- */

static PyObject *scenario_dump(PyObject *self, PyObject *unused) {
  (void)unused;
  const size_t need = rc_scenario_dump(SCENARIO(self), NULL, 0);
  char *text = PyMem_Malloc(need + 1);
  if (text == NULL) {
    return PyErr_NoMemory();
  }
  rc_scenario_dump(SCENARIO(self), text, need + 1);
  PyObject *s = PyUnicode_FromStringAndSize(text, (Py_ssize_t)need);
  PyMem_Free(text);
  return s;
}

static PyObject *scenario_configuration_index(PyObject *self, PyObject *arg) {
  int c;
  return ext_configuration_arg(SYSTEM(self), arg, 0, &c) ? NULL : PyLong_FromLong(c);
}

static PyObject *scenario_allowed(PyObject *self, PyObject *arg) {
  size_t step;
  if (ext_step_arg(MISSION(self), arg, &step) != 0) {
    return NULL;
  }
  uint16_t *list = PyMem_Malloc(RC_MAX_CONFIGURATIONS * sizeof *list);
  if (list == NULL) {
    return PyErr_NoMemory();
  }
  const size_t n = rc_system_allowed_list(SYSTEM(self), step, list);
  PyObject *t = PyTuple_New((Py_ssize_t)n);
  for (size_t k = 0; t != NULL && k < n; k++) {
    PyTuple_SET_ITEM(t, (Py_ssize_t)k, PyLong_FromLong(list[k]));
  }
  PyMem_Free(list);
  return t;
}

static PyObject *scenario_fallback(PyObject *self, PyObject *arg) {
  size_t step;
  return ext_step_arg(MISSION(self), arg, &step) ? NULL
                                                 : PyLong_FromLong(rc_system_fallback(SYSTEM(self), step));
}

static PyObject *scenario_sample(PyObject *self, PyObject *args, PyObject *kwargs) {
  static char *keywords[] = {"n", "rng", "particle_set", NULL};
  Py_ssize_t n;
  PyObject *rng_obj = NULL, *kind_obj = NULL;
  rc_particle_set_t kind;
  if (!PyArg_ParseTupleAndKeywords(args, kwargs, "n|OO:sample", keywords, &n, &rng_obj,
                                   &kind_obj) ||
      ext_particle_set_arg(kind_obj, &kind) != 0) {
    return NULL;
  }
  if (n < 1 || n > RC_MAX_PARTICLES) {
    return ext_raise(RC_E_INVALID_ARG, "sample", "n must be 1..100000");
  }
  rc_rng_t local, *rng;
  const int bad = ext_rng_arg(rng_obj, &local, &rng);
  ext_set_t set;
  if (bad || ext_set_alloc(&set, SYSTEM(self), (size_t)n) != 0) {
    return NULL;
  }
  rc_status_t st = rc_lowdisc_sample_prior(&set.set, (size_t)n, SYSTEM(self), kind, rng);
  PyObject *out = st == RC_OK ? ext_particles_from_set(&set.set) : ext_raise(st, "sample", NULL);
  ext_set_free(&set);
  return out;
}

static PyObject *scenario_validate(PyObject *self, PyObject *arg) {
  ext_set_t set;
  if (ext_set_from_arg(SYSTEM(self), arg, &set) != 0) {
    return NULL;
  }
  PyObject *out = ext_particles_from_set(&set.set);
  ext_set_free(&set);
  return out;
}

/* The particles, configuration and step of propagate, risk and short. */
static int step_args(PyObject *self, PyObject *args, PyObject *kwargs, const char *fmt,
                     ext_set_t *set, int *c, size_t *step) {
  static char *keywords[] = {"particles", "configuration", "step", NULL};
  PyObject *particles, *config, *step_obj;
  if (!PyArg_ParseTupleAndKeywords(args, kwargs, fmt, keywords, &particles, &config, &step_obj) ||
      ext_configuration_arg(SYSTEM(self), config, 0, c) != 0 ||
      ext_step_arg(MISSION(self), step_obj, step) != 0) {
    return -1;
  }
  return ext_set_from_arg(SYSTEM(self), particles, set);
}

static PyObject *scenario_propagate(PyObject *self, PyObject *args, PyObject *kwargs) {
  ext_set_t set;
  int c;
  size_t step;
  if (step_args(self, args, kwargs, "OOO:propagate", &set, &c, &step) != 0) {
    return NULL;
  }
  rc_status_t st = RC_E_NO_MEMORY;
  ext_scenario_t *sc = (ext_scenario_t *)self;
  EXT_KINDS_RESET(sc);
  rc_powerchain_t *pc = rc_powerchain_create(SYSTEM(self), set.set.count);
  if (pc != NULL) {
    Py_BEGIN_ALLOW_THREADS;
    st = rc_powerchain_transition(pc, &set.set, &set.set, (size_t)c, &MISSION(self)->demand[step]);
    Py_END_ALLOW_THREADS;
  }
  rc_powerchain_destroy(pc);
  PyObject *out = EXT_KINDS_RAISE(sc)  ? NULL
                  : st == RC_OK ? ext_particles_from_set(&set.set)
                                : ext_raise(st, "propagate", NULL);
  ext_set_free(&set);
  return out;
}

static PyObject *scenario_risk(PyObject *self, PyObject *args, PyObject *kwargs) {
  ext_set_t set;
  int c;
  size_t step;
  if (step_args(self, args, kwargs, "OOO:risk", &set, &c, &step) != 0) {
    return NULL;
  }
  EXT_KINDS_RESET((ext_scenario_t *)self);
  const double risk =
      rc_powerchain_risk(SYSTEM(self), &set.set, (size_t)c, &MISSION(self)->demand[step]);
  ext_set_free(&set);
  return EXT_KINDS_RAISE((ext_scenario_t *)self) ? NULL : PyFloat_FromDouble(risk);
}

static PyObject *scenario_short(PyObject *self, PyObject *args, PyObject *kwargs) {
  ext_set_t set;
  int c;
  size_t step;
  if (step_args(self, args, kwargs, "OOO:short", &set, &c, &step) != 0) {
    return NULL;
  }
  npy_intp dims[1] = {(npy_intp)set.set.count};
  PyObject *a = PyArray_SimpleNew(1, dims, NPY_BOOL);
  EXT_KINDS_RESET((ext_scenario_t *)self);
  for (size_t i = 0; a != NULL && i < set.set.count; i++) {
    ((npy_bool *)PyArray_DATA((PyArrayObject *)a))[i] = (npy_bool)rc_powerchain_is_short(
        SYSTEM(self), &set.set, i, (size_t)c, &MISSION(self)->demand[step]);
  }
  ext_set_free(&set);
  if (EXT_KINDS_RAISE((ext_scenario_t *)self)) {
    Py_CLEAR(a);
  }
  return a;
}

static PyObject *scenario_read(PyObject *self, PyObject *args, PyObject *kwargs) {
  PyObject *truth = NULL, *rng_arg = NULL;
  if (!PyArg_ParseTuple(args, "O|O:read", &truth, &rng_arg)) {
    return NULL;
  }
  PyObject *kw = kwargs ? PyDict_Copy(kwargs) : PyDict_New();
  PyObject *popped = ext_pop(kw, "rng"), *out = NULL;
  rc_monitor_params_t mp;
  rc_rng_t local, *rng;
  ext_set_t set = {0};
  if (kw == NULL || ext_monitor_params(kw, &mp) != 0 || ext_unexpected_kwargs("read", kw) ||
      ext_rng_arg(popped ? popped : rng_arg, &local, &rng) != 0 ||
      ext_set_from_arg(SYSTEM(self), truth, &set) != 0) {
    goto done;
  }
  if (set.set.count != 1) {
    ext_raise(RC_E_INVALID_ARG, "read", "the true vehicle is a Particles of one particle");
    goto done;
  }
  double reading[RC_MAX_STATE_DIM];
  rc_monitor_read(&mp, SYSTEM(self), &set.set, 0, rng, reading);
  out = vector(SYSTEM(self)->state_dim, reading, sizeof(double));
done:
  ext_set_free(&set);
  Py_XDECREF(popped);
  Py_XDECREF(kw);
  return out;
}

static PyObject *scenario_reading_loglik(PyObject *self, PyObject *args, PyObject *kwargs) {
  static char *keywords[] = {"particles", "reading", NULL};
  PyObject *particles, *reading_obj;
  if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OO:reading_loglik", keywords, &particles,
                                   &reading_obj)) {
    return NULL;
  }
  double reading[RC_MAX_STATE_DIM];
  if (ext_reading_arg(SYSTEM(self), reading_obj, reading) != 0) {
    return NULL;
  }
  rc_reading_model_t model;
  rc_monitor_reading_model(SYSTEM(self), &model);
  if (!rc_monitor_reading_ok(&model, reading)) {
    return ext_raise(RC_E_INVALID_ARG, "reading",
                     "not finite where a unit is read, or not above 0 where the reading is "
                     "log-normal");
  }
  ext_set_t set;
  if (ext_set_from_arg(SYSTEM(self), particles, &set) != 0) {
    return NULL;
  }
  npy_intp dims[1] = {(npy_intp)set.set.count};
  PyObject *a = PyArray_SimpleNew(1, dims, NPY_FLOAT64);
  for (size_t i = 0; a != NULL && i < set.set.count; i++) {
    ((double *)PyArray_DATA((PyArrayObject *)a))[i] =
        rc_monitor_reading_loglik(&model, &set.set, i, reading);
  }
  ext_set_free(&set);
  return a;
}

static PyObject *scenario_repr(PyObject *self) {
  return PyUnicode_FromFormat("<reconf.Scenario %U: %zu units, %zu configurations, %zu steps>",
                              ((ext_scenario_t *)self)->path, SYSTEM(self)->units,
                              SYSTEM(self)->configurations, MISSION(self)->steps);
}

#define KW(f) (PyCFunction)(void (*)(void))(f), METH_VARARGS | METH_KEYWORDS

static PyMethodDef scenario_methods[] = {
    {"dump", scenario_dump, METH_NOARGS, "The whole scenario as scenario-file text."},
    {"configuration_index", scenario_configuration_index, METH_O,
     "configuration_index(name_or_index): the configuration's index in the list."},
    {"allowed", scenario_allowed, METH_O,
     "allowed(step): indices of the configurations step (0-based) allows."},
    {"fallback", scenario_fallback, METH_O,
     "fallback(step): the standard configuration when allowed, else the allowed one running\n"
     "the most units; -1 when the step allows none."},
    {"sample", KW(scenario_sample),
     "sample(n, rng=1, particle_set='sobol'): n particles from the priors at the initial\n"
     "states (Eqs. 19, 21), independent ('random') or scrambled Sobol points ('sobol')."},
    {"validate", scenario_validate, METH_O,
     "validate(particles): the set as the library takes it for this system (checked, weights\n"
     "normalised), or reconf.InputError saying what is wrong."},
    {"propagate", KW(scenario_propagate),
     "propagate(particles, configuration, step): the set after one step (Eqs. 7-8)."},
    {"risk", KW(scenario_risk),
     "risk(particles, configuration, step): the weighted fraction of particles (end-of-step\n"
     "states) short under the configuration (Eq. 9)."},
    {"short", KW(scenario_short),
     "short(particles, configuration, step): per particle, whether it is short."},
    {"read", KW(scenario_read),
     "read(truth, rng=1, **monitor): one noisy reading of every unit of a one-particle set\n"
     "(rc_monitor_read; monitor settings as in monitor_defaults())."},
    {"reading_loglik", KW(scenario_reading_loglik),
     "reading_loglik(particles, reading): per particle, the log-likelihood of the reading (as\n"
     "read returns it) up to a constant of the scenario alone (rc_monitor_reading_loglik)."},
    {NULL, NULL, 0, NULL},
};

PyTypeObject ext_scenario_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "reconf.Scenario",
    .tp_basicsize = sizeof(ext_scenario_t),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Scenario(text=None, *, path=None): the built-in reference scenario, or scenario-\n"
              "file text applied on top of it (docs/scenario.md, docs/system.md). reconf.load(path)\n"
              "reads a file. Bad text raises reconf.InputError with the library's\n"
              "'path:line: [section] key: message'.",
    .tp_new = PyType_GenericNew,
    .tp_init = scenario_init,
    .tp_dealloc = scenario_dealloc,
    .tp_repr = scenario_repr,
    .tp_methods = scenario_methods,
    .tp_getset = scenario_getset,
};
