/* reconf.plan: one MCTSUP decision from a particle set, with the planner of
 * reconf/parallel.h (with one thread exactly rc_planner_plan), run without
 * the GIL; and the planner's arena, shared with simulate(). */
#include "ext.h"

#include <string.h>

int ext_planner_open(ext_planner_t *ep, const ext_planner_settings_t *s, const rc_system_t *sys) {
  const size_t bytes = (size_t)(s->memory_mib * 1024.0 * 1024.0);
  ep->par = NULL;
  ep->arena = PyMem_RawMalloc(bytes);
  if (ep->arena == NULL) {
    PyErr_NoMemory();
    return -1;
  }
  rc_status_t st = RC_OK;
  ep->par = rc_parallel_create(&s->cfg, s->threads, sys, (rc_integrator_kind_t)s->integrator,
                               s->rk4_substeps, ep->arena, bytes, &st);
  if (ep->par == NULL) {
    char detail[160];
    snprintf(detail, sizeof detail, "memory_mib %g with %u thread%s: %s", s->memory_mib,
             s->threads, s->threads == 1 ? "" : "s", rc_strerror(st));
    ext_planner_close(ep);
    ext_raise_input(st, "planner", detail);
    return -1;
  }
  return 0;
}

void ext_planner_close(ext_planner_t *ep) {
  rc_parallel_destroy(ep->par);
  PyMem_RawFree(ep->arena);
  ep->par = NULL;
  ep->arena = NULL;
}

/* 1-D arrays of `n` values. */
static PyObject *int_array(const int *values, size_t n) {
  npy_intp dims[1] = {(npy_intp)n};
  PyObject *a = PyArray_SimpleNew(1, dims, NPY_INT64);
  for (size_t i = 0; a != NULL && i < n; i++) {
    ((npy_int64 *)PyArray_DATA((PyArrayObject *)a))[i] = values[i];
  }
  return a;
}

static PyObject *double_array(const double *values, size_t n) {
  npy_intp dims[1] = {(npy_intp)n};
  PyObject *a = PyArray_SimpleNew(1, dims, NPY_FLOAT64);
  if (a != NULL && n > 0) {
    memcpy(PyArray_DATA((PyArrayObject *)a), values, n * sizeof(double));
  }
  return a;
}

PyObject *ext_configuration_names(const rc_system_t *sys, const int *configs, size_t n) {
  PyObject *list = PyList_New((Py_ssize_t)n);
  for (size_t k = 0; list != NULL && k < n; k++) {
    char name[RC_CONFIGURATION_NAME_MAX] = "none";
    if (configs[k] >= 0) {
      rc_system_configuration_name(sys, (size_t)configs[k], name, sizeof name);
    }
    PyObject *s = PyUnicode_FromString(name);
    if (s == NULL) {
      Py_CLEAR(list);
      break;
    }
    PyList_SET_ITEM(list, (Py_ssize_t)k, s);
  }
  return list;
}

static PyObject *stats_counts(const rc_planner_stats_t *s);

/* The search's statistics; the phases' and the exact solution's added to
 * the dict of the counts. */
static PyObject *stats_dict(const rc_planner_stats_t *s) {
  PyObject *d = stats_counts(s);
  PyObject *more = d == NULL ? NULL : Py_BuildValue(
      "{sNsNsNsKsKsKsKsKsKsKsKsdsdsdsdsd}", "exact", PyBool_FromLong(s->exact), "exact_complete",
      PyBool_FromLong(s->exact_complete), "first_plan_lossless",
      PyBool_FromLong(s->first_plan_lossless), "exact_nodes", (unsigned long long)s->exact_nodes,
      "exact_leaves", (unsigned long long)s->exact_leaves, "exact_pruned",
      (unsigned long long)s->exact_pruned, "tree_improved_at",
      (unsigned long long)s->tree_improved_at, "improve_kicks",
      (unsigned long long)s->improve_kicks, "kick_wins", (unsigned long long)s->kick_wins,
      "work_before_kicks", (unsigned long long)s->work_before_kicks, "kick_work",
      (unsigned long long)s->kick_work, "first_plan_seconds", s->first_plan_seconds,
      "exact_seconds", s->exact_seconds, "tree_seconds", s->tree_seconds, "descent_seconds",
      s->descent_seconds, "restart_seconds", s->restart_seconds);
  if (more == NULL || PyDict_Update(d, more) != 0) {
    Py_XDECREF(more);
    Py_XDECREF(d);
    return NULL;
  }
  Py_DECREF(more);
  return d;
}

static PyObject *stats_counts(const rc_planner_stats_t *s) {
  return Py_BuildValue(
      "{sKsnsnsnsnsnsnsnsnsKsKsIsKsKsKsKsKsdsNsNsN}", "iterations",
      (unsigned long long)s->iterations, "nodes", (Py_ssize_t)s->nodes, "node_capacity",
      (Py_ssize_t)s->node_capacity, "stored_sets", (Py_ssize_t)s->stored_sets, "set_capacity",
      (Py_ssize_t)s->set_capacity, "group_sets", (Py_ssize_t)s->group_sets, "group_capacity",
      (Py_ssize_t)s->group_capacity, "arena_bytes", (Py_ssize_t)s->arena_bytes, "arena_size",
      (Py_ssize_t)s->arena_size, "group_steps", (unsigned long long)s->group_steps,
      "reused_group_steps", (unsigned long long)s->reused_group_steps, "rollout_skipped_groups",
      s->rollout_skipped_groups, "particle_steps", (unsigned long long)s->particle_steps,
      "exact_replays", (unsigned long long)s->exact_replays, "improve_trials",
      (unsigned long long)s->improve_trials, "improvements", (unsigned long long)s->improvements,
      "improve_skipped", (unsigned long long)s->improve_skipped, "seconds", s->seconds,
      "arena_full", PyBool_FromLong(s->arena_full), "deadline_hit",
      PyBool_FromLong(s->deadline_hit), "cancelled", PyBool_FromLong(s->cancelled));
}

PyObject *ext_plan_dict(const rc_system_t *sys, const rc_plan_t *plan) {
  PyObject *configs = ext_configuration_names(sys, plan->plan, plan->steps);
  PyObject *indices = int_array(plan->plan, plan->steps);
  PyObject *risk = double_array(plan->predicted_risk, plan->steps);
  PyObject *stats = stats_dict(&plan->stats);
  if (configs == NULL || indices == NULL || risk == NULL || stats == NULL) {
    Py_XDECREF(configs);
    Py_XDECREF(indices);
    Py_XDECREF(risk);
    Py_XDECREF(stats);
    return NULL;
  }
  return Py_BuildValue("{sisNsNsNsdsdsdsdsnsdsN}", "chosen", plan->chosen, "configurations",
                       configs, "indices", indices, "predicted_risk", risk,
                       "predicted_summed_risk", plan->predicted_summed_risk, "predicted_success",
                       plan->predicted_success, "predicted_steps_met", plan->predicted_steps_met,
                       "predicted_loss", plan->predicted_loss, "tree_depth", (Py_ssize_t)plan->tree_depth, "search_return",
                       plan->search_return, "stats", stats);
}

/* step, previous and rng of plan(), popped from kw. */
static int plan_args(const ext_scenario_t *sc, PyObject *kw, size_t *step, int *previous,
                     rc_rng_t *local, rc_rng_t **rng) {
  const rc_system_t *sys = &sc->scenario->system;
  PyObject *step_obj = ext_pop(kw, "step"), *prev_obj = ext_pop(kw, "previous");
  PyObject *rng_obj = ext_pop(kw, "rng");
  *step = 0;
  *previous = rc_system_standard(sys); /* reconf-sim's before its first step */
  int rc = step_obj ? ext_step_arg(&sc->mission, step_obj, step) : 0;
  rc = rc ? rc : prev_obj ? ext_configuration_arg(sys, prev_obj, 1, previous) : 0;
  rc = rc ? rc : ext_rng_arg(rng_obj, local, rng);
  Py_XDECREF(step_obj);
  Py_XDECREF(prev_obj);
  Py_XDECREF(rng_obj);
  return rc;
}

PyObject *ext_plan(PyObject *self, PyObject *args, PyObject *kwargs) {
  (void)self;
  PyObject *sc_obj, *particles;
  if (!PyArg_ParseTuple(args, "OO:plan", &sc_obj, &particles)) {
    return NULL;
  }
  ext_scenario_t *sc = ext_scenario_arg(sc_obj);
  PyObject *kw = kwargs ? PyDict_Copy(kwargs) : PyDict_New();
  ext_set_t root = {0};
  ext_planner_t ep = {0};
  rc_plan_t *plan = PyMem_Malloc(sizeof *plan);
  PyObject *out = NULL;
  size_t step;
  int previous;
  rc_rng_t local, *rng;
  ext_planner_settings_t s;
  if (sc == NULL || kw == NULL || plan == NULL ||
      ext_set_from_arg(&sc->scenario->system, particles, &root) != 0 ||
      plan_args(sc, kw, &step, &previous, &local, &rng) != 0 ||
      ext_planner_settings(kw, root.set.count, &s) != 0 || ext_unexpected_kwargs("plan", kw) ||
      ext_planner_open(&ep, &s, &sc->scenario->system) != 0) {
    if (plan == NULL && !PyErr_Occurred()) {
      PyErr_NoMemory();
    }
    goto done;
  }
  /* Without the GIL the planner draws from a copy: another thread may use
   * the same Rng meanwhile without a race (and sees its state of before). */
  rc_status_t st;
  rc_rng_t work = *rng;
  EXT_KINDS_RESET(sc);
  Py_BEGIN_ALLOW_THREADS;
  st = rc_parallel_plan(ep.par, &root.set, &sc->mission, step, previous, &work, plan);
  Py_END_ALLOW_THREADS;
  *rng = work;
  out = EXT_KINDS_RAISE(sc) ? NULL
        : st == RC_OK       ? ext_plan_dict(&sc->scenario->system, plan)
                            : ext_raise(st, "plan", NULL);
done:
  ext_planner_close(&ep);
  ext_set_free(&root);
  PyMem_Free(plan);
  Py_XDECREF(kw);
  return out;
}
