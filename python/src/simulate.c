/* reconf.simulate: a closed-loop mission under a policy, reconf-sim's run
 * (the library's rc_sim_*, reconf/simulation.h), without the GIL; per step
 * the configuration, risk, decision time, the true vehicle's shortfall, the
 * status and the quartiles of every unit's state, as arrays. */
#include "ext.h"

#include <string.h>

/* What every step gave, in C arrays until the run is over. */
typedef struct {
  size_t steps, units;
  int configuration[RC_MAX_STEPS];
  double risk[RC_MAX_STEPS];
  double decision_s[RC_MAX_STEPS];
  double speed_mps[RC_MAX_STEPS]; /* the true vehicle's (its own draw when uncertain) */
  double power_kw[RC_MAX_STEPS];
  signed char true_short[RC_MAX_STEPS];
  const char *status[RC_MAX_STEPS];
  double quartile[RC_MAX_STEPS][RC_MAX_UNITS][3];
} record_t;

/* The run, every call without Python objects (it runs without the GIL). */
static rc_status_t run(rc_sim_t *sim, rc_sim_policy_t policy, rc_parallel_t *planner,
                       const rc_system_t *sys, const rc_mission_t *mission, double *scratch,
                       record_t *rec, size_t *failed_step) {
  static const double levels[3] = {0.25, 0.5, 0.75};
  for (size_t t = 0; t < mission->steps; t++) {
    rc_sim_decision_t d;
    rc_sim_step_t out;
    rc_status_t st = rc_sim_step(sim, policy, planner, mission, t, &d, &out);
    if (st != RC_OK) {
      *failed_step = t;
      return st;
    }
    rec->configuration[t] = d.configuration;
    rec->decision_s[t] = d.decision_s;
    rec->status[t] = d.status;
    rec->risk[t] = out.risk;
    rec->speed_mps[t] = out.speed_mps;
    rec->power_kw[t] = out.power_kw;
    rec->true_short[t] = (signed char)out.true_short;
    for (size_t u = 0; u < sys->units; u++) {
      for (int k = 0; k < 3; k++) {
        rec->quartile[t][u][k] =
            rc_particles_state_quantile(rc_sim_estimate(sim), sys->unit[u].state_dim, levels[k],
                                        scratch);
      }
    }
    rec->steps = t + 1;
  }
  return RC_OK;
}

static PyObject *array_of(int type, int ndim, const npy_intp *dims, const void *data,
                          size_t item) {
  PyObject *a = PyArray_SimpleNew(ndim, (npy_intp *)dims, type);
  size_t n = 1;
  for (int k = 0; k < ndim; k++) {
    n *= (size_t)dims[k];
  }
  if (a != NULL && n > 0) {
    memcpy(PyArray_DATA((PyArrayObject *)a), data, n * item);
  }
  return a;
}

static PyObject *step_arrays(const rc_system_t *sys, const record_t *rec) {
  const npy_intp steps = (npy_intp)rec->steps;
  npy_intp qdims[3] = {steps, (npy_intp)sys->units, 3};
  double q[RC_MAX_STEPS * RC_MAX_UNITS * 3];
  npy_int64 config[RC_MAX_STEPS], step_no[RC_MAX_STEPS];
  for (npy_intp t = 0; t < steps; t++) {
    for (size_t u = 0; u < sys->units; u++) {
      memcpy(&q[((size_t)t * sys->units + u) * 3], rec->quartile[t][u], 3 * sizeof(double));
    }
    config[t] = rec->configuration[t];
    step_no[t] = t + 1;
  }
  PyObject *names = ext_configuration_names(sys, rec->configuration, rec->steps);
  PyObject *status = PyList_New(steps);
  for (npy_intp t = 0; status && t < steps; t++) {
    PyList_SET_ITEM(status, t, PyUnicode_FromString(rec->status[t]));
  }
  return Py_BuildValue(
      "{sNsNsNsNsNsNsNsNsNsN}", "step", array_of(NPY_INT64, 1, &steps, step_no, 8), "speed_mps",
      array_of(NPY_FLOAT64, 1, &steps, rec->speed_mps, 8), "power_kw",
      array_of(NPY_FLOAT64, 1, &steps, rec->power_kw, 8), "configuration",
      array_of(NPY_INT64, 1, &steps, config, 8), "configuration_name", names, "risk",
      array_of(NPY_FLOAT64, 1, &steps, rec->risk, 8), "decision_s",
      array_of(NPY_FLOAT64, 1, &steps, rec->decision_s, 8), "true_short",
      array_of(NPY_INT8, 1, &steps, rec->true_short, 1), "status", status, "state_quartiles",
      array_of(NPY_FLOAT64, 3, qdims, q, 8));
}

static PyObject *summary_dict(rc_sim_t *sim) {
  rc_sim_summary_t s;
  rc_sim_summary(sim, &s);
  const rc_particles_t *truth = rc_sim_truth(sim);
  return Py_BuildValue("{sdsdsNsnsNsnsdsNsN}", "summed_risk", s.summed_risk, "last_risk",
                       s.last_risk, "success", PyBool_FromLong(s.success), "short_steps",
                       (Py_ssize_t)s.short_steps, "first_short",
                       s.first_short ? PyLong_FromSize_t(s.first_short) : Py_NewRef(Py_None),
                       "unplannable", (Py_ssize_t)s.unplannable, "decision_s_total",
                       s.decision_s, "estimate", ext_particles_from_set(rc_sim_estimate(sim)),
                       "truth", truth ? ext_particles_from_set(truth) : Py_NewRef(Py_None));
}

/* policy, monitor, demand_model, particles, seed, estimate, particle_set: popped from kw. */
typedef struct {
  rc_sim_policy_t policy;
  rc_particle_set_t particle_set;
  rc_sim_monitor_t monitor;
  rc_demand_model_t demand_model;
  size_t particles;
  uint64_t seed;
  ext_set_t estimate; /* mem NULL: sample the priors */
} sim_args_t;

static int name_arg(PyObject *kw, const char *key, const char *def, int policy, int *out) {
  PyObject *v = ext_pop(kw, key);
  const char *name = v == NULL ? def : PyUnicode_Check(v) ? PyUnicode_AsUTF8(v) : NULL;
  rc_sim_policy_t p;
  rc_sim_monitor_t m;
  rc_status_t st = policy ? rc_sim_policy_parse(name, &p) : rc_sim_monitor_parse(name, &m);
  Py_XDECREF(v);
  if (st != RC_OK) {
    ext_raise(st, key, policy ? "must be 'standard', 'greedy' or 'mctsup'" : "must be 'pf' or 'none'");
    return -1;
  }
  *out = policy ? (int)p : (int)m;
  return 0;
}

/* demand_model="distribution" or "mean" (docs/demand.md). */
static int demand_model_arg(PyObject *kw, rc_demand_model_t *out) {
  PyObject *v = ext_pop(kw, "demand_model");
  const char *name = v == NULL ? "distribution" : PyUnicode_Check(v) ? PyUnicode_AsUTF8(v) : NULL;
  rc_status_t st = rc_demand_model_parse(name, out);
  Py_XDECREF(v);
  if (st != RC_OK) {
    ext_raise(st, "demand_model", "must be 'distribution' or 'mean'");
    return -1;
  }
  return 0;
}

static int sim_args(const rc_system_t *sys, PyObject *kw, sim_args_t *a) {
  int policy, monitor;
  memset(a, 0, sizeof *a);
  if (name_arg(kw, "policy", "standard", 1, &policy) || name_arg(kw, "monitor", "pf", 0, &monitor) ||
      demand_model_arg(kw, &a->demand_model)) {
    return -1;
  }
  a->policy = (rc_sim_policy_t)policy;
  a->monitor = (rc_sim_monitor_t)monitor;
  PyObject *n = ext_pop(kw, "particles"), *seed = ext_pop(kw, "seed");
  PyObject *est = ext_pop(kw, "estimate"), *kind = ext_pop(kw, "particle_set");
  int rc = ext_particle_set_arg(kind, &a->particle_set);
  Py_XDECREF(kind);
  a->particles = n ? (size_t)PyLong_AsSsize_t(n) : 100;
  if (n && (!PyLong_Check(n) || PyErr_Occurred() || a->particles < 1 ||
            a->particles > RC_MAX_PARTICLES)) {
    PyErr_Clear();
    rc = (ext_raise(RC_E_INVALID_ARG, "particles", "must be an int 1..100000"), -1);
  }
  a->seed = 1;
  rc = rc == 0 && seed != NULL ? ext_seed_arg(seed, &a->seed) : rc;
  if (rc == 0 && est != NULL && est != Py_None) {
    rc = ext_set_from_arg(sys, est, &a->estimate);
    if (rc == 0 && n != NULL && a->estimate.set.count != a->particles) {
      rc = (ext_raise(RC_E_SIZE_MISMATCH, "estimate", "its count is not `particles`"), -1);
    }
    a->particles = rc == 0 ? a->estimate.set.count : a->particles;
  }
  Py_XDECREF(n);
  Py_XDECREF(seed);
  Py_XDECREF(est);
  return rc;
}

PyObject *ext_simulate(PyObject *self, PyObject *args, PyObject *kwargs) {
  (void)self;
  PyObject *sc_obj;
  if (!PyArg_ParseTuple(args, "O:simulate", &sc_obj)) {
    return NULL;
  }
  ext_scenario_t *sc = ext_scenario_arg(sc_obj);
  PyObject *kw = kwargs ? PyDict_Copy(kwargs) : PyDict_New();
  sim_args_t a = {0};
  ext_planner_settings_t s;
  rc_monitor_params_t mp;
  ext_planner_t ep = {0};
  rc_sim_t *sim = NULL;
  record_t *rec = PyMem_Calloc(1, sizeof *rec);
  double *scratch = NULL;
  PyObject *out = NULL;
  if (sc == NULL || kw == NULL || rec == NULL) {
    goto done;
  }
  const rc_system_t *sys = &sc->scenario->system;
  if (sim_args(sys, kw, &a) != 0 || ext_planner_settings(kw, a.particles, &s) != 0 ||
      ext_monitor_params(kw, &mp) != 0 || ext_unexpected_kwargs("simulate", kw) ||
      (a.policy == RC_SIM_MCTSUP && ext_planner_open(&ep, &s, sys) != 0)) {
    goto done;
  }
  rc_status_t st = RC_OK;
  EXT_KINDS_RESET(sc);
  sim = rc_sim_create(sys, a.particles, a.monitor, &mp, &st);
  scratch = PyMem_Malloc(a.particles * sizeof *scratch);
  st = sim == NULL ? st : scratch == NULL ? RC_E_NO_MEMORY : RC_OK;
  st = st ? st : rc_sim_set_particle_set(sim, a.particle_set);
  st = st ? st : rc_sim_set_demand_model(sim, a.demand_model);
  st = st ? st : rc_sim_start(sim, a.seed, a.estimate.mem ? &a.estimate.set : NULL);
  if (st != RC_OK) {
    if (EXT_KINDS_RAISE(sc) == 0) {
      ext_raise(st, "simulate", NULL);
    }
    goto done;
  }
  size_t failed = 0;
  Py_BEGIN_ALLOW_THREADS;
  st = run(sim, a.policy, ep.par, sys, &sc->mission, scratch, rec, &failed);
  Py_END_ALLOW_THREADS;
  if (EXT_KINDS_RAISE(sc) != 0) {
    goto done;
  }
  if (st != RC_OK) {
    char what[64];
    snprintf(what, sizeof what, "simulate: step %zu", failed + 1);
    ext_raise(st, what, NULL);
    goto done;
  }
  out = step_arrays(sys, rec);
  PyObject *summary = out ? summary_dict(sim) : NULL;
  if (summary == NULL || PyDict_Update(out, summary) != 0) {
    Py_CLEAR(out);
  }
  Py_XDECREF(summary);
done:
  rc_sim_destroy(sim);
  ext_planner_close(&ep);
  ext_set_free(&a.estimate);
  PyMem_Free(scratch);
  PyMem_Free(rec);
  Py_XDECREF(kw);
  if (out == NULL && !PyErr_Occurred()) {
    PyErr_NoMemory();
  }
  return out;
}
