/* Keyword settings of plan(), simulate(), Scenario.read() and Filter: one
 * table per struct, each entry a keyword, its kind, its field and its range,
 * so that parsing, checking and the defaults dicts come from one place. The
 * defaults are the library's (rc_planner_config_default,
 * rc_monitor_params_default) and, for how the planner runs, reconf-sim's. */
#include "ext.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

typedef enum {
  SET_U64,      /* uint64_t in [min, max] */
  SET_SIZE,     /* size_t in [min, max] */
  SET_SIZE_ALL, /* size_t; None = SIZE_MAX (as many as fit) */
  SET_UNSIGNED, /* unsigned in [min, max] */
  SET_DOUBLE,   /* finite double in [min, max] (above min when min_open) */
  SET_BOOL,     /* int 0 or 1, from a bool */
  SET_CHOICE,   /* int: the index of a name in choices */
} set_kind_t;

typedef struct {
  const char *name;
  set_kind_t kind;
  size_t offset;
  double min, max;
  int min_open;
  const char *const *choices; /* SET_CHOICE, NULL-terminated, in the enum's order */
} setting_t;

/* The enums' names, in their order (reconf-sim's spellings). */
static const char *const rollout_names[] = {"uniform", "feasible", "standard", "balanced", NULL};
static const char *const objective_names[] = {"summed-risk", "mission-success",
                                              "time-to-shortfall", "success-then-time",
                                              "success-then-steps", NULL};
static const char *const answer_names[] = {"best-sequence", "most-visited", NULL};
static const char *const improve_names[] = {"none", "local", NULL};
static const char *const integrator_names[] = {"cvode", "rk4", NULL};

/* The choice fields, as ints, before they are copied into the config. */
typedef struct {
  ext_planner_settings_t s;
  int rollout, objective, answer, improve;
} planner_fields_t;

#define PF(field) offsetof(planner_fields_t, field)

static const setting_t planner_table[] = {
    {"iterations", SET_U64, PF(s.cfg.iterations), 0, 4294967295.0, 0, NULL},
    {"deadline_ms", SET_DOUBLE, PF(s.cfg.deadline_ms), 0, 1e9, 0, NULL},
    {"exploration", SET_DOUBLE, PF(s.cfg.exploration), 0, 1e6, 0, NULL},
    {"rollout", SET_CHOICE, PF(rollout), 0, 0, 0, rollout_names},
    {"rollout_particles", SET_SIZE, PF(s.cfg.rollout_particles), 1, RC_MAX_PARTICLES, 0, NULL},
    {"exact_margin", SET_DOUBLE, PF(s.cfg.exact_margin), 0, 1e6, 0, NULL},
    {"objective", SET_CHOICE, PF(objective), 0, 0, 0, objective_names},
    {"change_penalty", SET_DOUBLE, PF(s.cfg.change_penalty), 0, 1e6, 0, NULL},
    {"max_stored_sets", SET_SIZE_ALL, PF(s.cfg.max_stored_sets), 0, 1e15, 0, NULL},
    {"answer", SET_CHOICE, PF(answer), 0, 0, 0, answer_names},
    {"improve", SET_CHOICE, PF(improve), 0, 0, 0, improve_names},
    {"greedy_seed", SET_BOOL, PF(s.cfg.greedy_seed), 0, 1, 0, NULL},
    {"improve_kicks", SET_UNSIGNED, PF(s.cfg.improve_kicks), 0, RC_MAX_IMPROVE_KICKS, 0, NULL},
    {"improve_min_kicks", SET_UNSIGNED, PF(s.cfg.improve_min_kicks), 0, RC_MAX_IMPROVE_KICKS, 0,
     NULL},
    {"improve_kick_share", SET_DOUBLE, PF(s.cfg.improve_kick_share), 0, RC_MAX_IMPROVE_KICK_SHARE,
     0, NULL},
    {"search_share", SET_DOUBLE, PF(s.cfg.search_share), 0, 1, 1, NULL},
    {"stall_iterations", SET_U64, PF(s.cfg.stall_iterations), 0, 4294967295.0, 0, NULL},
    {"exact_sequences", SET_U64, PF(s.cfg.exact_sequences), 0, RC_MAX_EXACT_SEQUENCES, 0, NULL},
    {"share_group_states", SET_BOOL, PF(s.cfg.share_group_states), 0, 1, 0, NULL},
    {"skip_safe_groups", SET_BOOL, PF(s.cfg.skip_safe_groups), 0, 1, 0, NULL},
    {"threads", SET_UNSIGNED, PF(s.threads), 1, RC_MAX_THREADS, 0, NULL},
    {"memory_mib", SET_DOUBLE, PF(s.memory_mib), 0.001, 1e6, 0, NULL},
    {"rollout_integrator", SET_CHOICE, PF(s.integrator), 0, 0, 0, integrator_names},
    {"rk4_substeps", SET_UNSIGNED, PF(s.rk4_substeps), 1, 1000, 0, NULL},
};

#define MP(field) offsetof(rc_monitor_params_t, field)

/* Moves per step are bounded (each re-simulates the history so far). */
static const setting_t monitor_table[] = {
    {"move_scale", SET_DOUBLE, MP(move_scale), 0, 100, 0, NULL},
    {"moves", SET_UNSIGNED, MP(moves), 0, 100, 0, NULL},
};

#define COUNT(table) (sizeof(table) / sizeof((table)[0]))

static int bad(const setting_t *e, const char *detail) {
  ext_raise(RC_E_INVALID_ARG, e->name, detail);
  return -1;
}

static int read_integer(const setting_t *e, PyObject *v, unsigned long long *out) {
  char detail[96];
  if (!PyLong_Check(v) || PyBool_Check(v)) {
    return bad(e, "must be an int");
  }
  const unsigned long long x = PyLong_AsUnsignedLongLong(v);
  if ((x == (unsigned long long)-1 && PyErr_Occurred()) || (double)x < e->min ||
      (double)x > e->max) {
    PyErr_Clear();
    snprintf(detail, sizeof detail, "must be an int from %.0f to %.0f", e->min, e->max);
    return bad(e, detail);
  }
  *out = x;
  return 0;
}

static int read_double(const setting_t *e, PyObject *v, double *out) {
  char detail[96];
  const double x = PyBool_Check(v) ? NAN : PyFloat_AsDouble(v);
  if (x == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    return bad(e, "must be a number");
  }
  if (!isfinite(x) || x < e->min || x > e->max || (e->min_open && x == e->min)) {
    snprintf(detail, sizeof detail, "must be a finite number %s %g and at most %g",
             e->min_open ? "above" : "from", e->min, e->max);
    return bad(e, detail);
  }
  *out = x;
  return 0;
}

static int read_choice(const setting_t *e, PyObject *v, int *out) {
  const char *name = PyUnicode_Check(v) ? PyUnicode_AsUTF8(v) : NULL;
  for (int i = 0; name != NULL && e->choices[i] != NULL; i++) {
    if (strcmp(name, e->choices[i]) == 0) {
      *out = i;
      return 0;
    }
  }
  char detail[160] = "must be one of";
  for (int i = 0; e->choices[i] != NULL; i++) {
    const size_t len = strlen(detail);
    snprintf(detail + len, sizeof detail - len, "%s '%s'", i ? "," : "", e->choices[i]);
  }
  return bad(e, detail);
}

/* Write value `v` of setting `e` into the struct at `base`. */
static int read_setting(const setting_t *e, PyObject *v, void *base) {
  char *field = (char *)base + e->offset;
  unsigned long long x;
  switch (e->kind) {
  case SET_SIZE_ALL:
    if (v == Py_None) {
      *(size_t *)field = SIZE_MAX;
      return 0;
    }
    /* fall through */
  case SET_SIZE:
    return read_integer(e, v, &x) ? -1 : (*(size_t *)field = (size_t)x, 0);
  case SET_U64:
    return read_integer(e, v, &x) ? -1 : (*(uint64_t *)field = (uint64_t)x, 0);
  case SET_UNSIGNED:
    return read_integer(e, v, &x) ? -1 : (*(unsigned *)field = (unsigned)x, 0);
  case SET_DOUBLE:
    return read_double(e, v, (double *)field);
  case SET_BOOL:
    if (!PyBool_Check(v)) {
      return bad(e, "must be True or False");
    }
    *(int *)field = v == Py_True;
    return 0;
  case SET_CHOICE:
    return read_choice(e, v, (int *)field);
  }
  return bad(e, "unknown kind");
}

/* Every entry of `table` present in `kwargs`, popped and written. */
static int read_table(const setting_t *table, size_t count, PyObject *kwargs, void *base) {
  for (size_t k = 0; k < count; k++) {
    PyObject *v = ext_pop(kwargs, table[k].name);
    const int rc = v ? read_setting(&table[k], v, base) : 0;
    Py_XDECREF(v);
    if (rc != 0) {
      return -1;
    }
  }
  return 0;
}

static PyObject *setting_value(const setting_t *e, const void *base) {
  const char *field = (const char *)base + e->offset;
  switch (e->kind) {
  case SET_SIZE_ALL:
    if (*(const size_t *)field == SIZE_MAX) {
      return Py_NewRef(Py_None);
    }
    /* fall through */
  case SET_SIZE:
    return PyLong_FromSize_t(*(const size_t *)field);
  case SET_U64:
    return PyLong_FromUnsignedLongLong(*(const uint64_t *)field);
  case SET_UNSIGNED:
    return PyLong_FromUnsignedLong(*(const unsigned *)field);
  case SET_DOUBLE:
    return PyFloat_FromDouble(*(const double *)field);
  case SET_BOOL:
    return PyBool_FromLong(*(const int *)field);
  case SET_CHOICE:
    return PyUnicode_FromString(e->choices[*(const int *)field]);
  }
  return NULL;
}

static PyObject *table_dict(const setting_t *table, size_t count, const void *base) {
  PyObject *d = PyDict_New();
  for (size_t k = 0; d != NULL && k < count; k++) {
    PyObject *v = setting_value(&table[k], base);
    if (v == NULL || PyDict_SetItemString(d, table[k].name, v) != 0) {
      Py_XDECREF(v);
      Py_CLEAR(d);
      break;
    }
    Py_DECREF(v);
  }
  return d;
}

/* The defaults for `particles`, with the choice fields as ints. */
static void planner_fields_default(planner_fields_t *f, size_t particles) {
  memset(f, 0, sizeof *f);
  rc_planner_config_default(&f->s.cfg, particles);
  f->s.cfg.deadline_ms = RC_DEFAULT_DEADLINE_MS; /* reconf-sim's and reconfd's */
  f->s.threads = 1;
  f->s.memory_mib = 64.0;
  f->s.integrator = (int)RC_INTEGRATOR_CVODE;
  f->s.rk4_substeps = 4;
  f->rollout = (int)f->s.cfg.rollout;
  f->objective = (int)f->s.cfg.objective;
  f->answer = (int)f->s.cfg.answer;
  f->improve = (int)f->s.cfg.improve;
}

int ext_planner_settings(PyObject *kwargs, size_t particles, ext_planner_settings_t *out) {
  planner_fields_t f;
  planner_fields_default(&f, particles);
  if (read_table(planner_table, COUNT(planner_table), kwargs, &f) != 0) {
    return -1;
  }
  f.s.cfg.rollout = (rc_rollout_policy_t)f.rollout;
  f.s.cfg.objective = (rc_objective_t)f.objective;
  f.s.cfg.answer = (rc_answer_t)f.answer;
  f.s.cfg.improve = (rc_improve_t)f.improve;
  const char *why = NULL;
  rc_status_t st = rc_planner_config_check(&f.s.cfg, &why);
  if (st != RC_OK) {
    ext_raise(st, "planner settings", why);
    return -1;
  }
  *out = f.s;
  return 0;
}

int ext_monitor_params(PyObject *kwargs, rc_monitor_params_t *out) {
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  if (read_table(monitor_table, COUNT(monitor_table), kwargs, &p) != 0) {
    return -1;
  }
  *out = p;
  return 0;
}

PyObject *ext_planner_defaults(PyObject *self, PyObject *args, PyObject *kwargs) {
  (void)self;
  static char *keywords[] = {"particles", NULL};
  Py_ssize_t n = 100;
  if (!PyArg_ParseTupleAndKeywords(args, kwargs, "|n:planner_defaults", keywords, &n)) {
    return NULL;
  }
  if (n < 1 || n > RC_MAX_PARTICLES) {
    return ext_raise(RC_E_INVALID_ARG, "particles", "must be 1..100000");
  }
  planner_fields_t f;
  planner_fields_default(&f, (size_t)n);
  return table_dict(planner_table, COUNT(planner_table), &f);
}

PyObject *ext_monitor_defaults(PyObject *self, PyObject *unused) {
  (void)self, (void)unused;
  rc_monitor_params_t p;
  rc_monitor_params_default(&p);
  return table_dict(monitor_table, COUNT(monitor_table), &p);
}

int ext_settings_agree(void) {
  for (int i = 0; rollout_names[i] != NULL; i++) {
    rc_rollout_policy_t p;
    if (rc_rollout_policy_parse(rollout_names[i], &p) != RC_OK || (int)p != i) {
      return 0;
    }
  }
  for (int i = 0; objective_names[i] != NULL; i++) {
    rc_objective_t o;
    if (rc_objective_parse(objective_names[i], &o) != RC_OK || (int)o != i) {
      return 0;
    }
  }
  return (int)RC_ANSWER_BEST_SEQUENCE == 0 && (int)RC_ANSWER_MOST_VISITED == 1 &&
         (int)RC_IMPROVE_NONE == 0 && (int)RC_IMPROVE_LOCAL == 1 && (int)RC_INTEGRATOR_CVODE == 0 &&
         (int)RC_INTEGRATOR_RK4 == 1;
}
