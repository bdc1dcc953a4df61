/* Shared by the sources of the extension module reconf._reconf: the Python
 * and numpy headers, the library, and the helpers every part uses (errors,
 * random generators, particle sets from arrays, configuration arguments).
 * docs/python.md describes the API. */
#ifndef RECONF_PYTHON_EXT_H
#define RECONF_PYTHON_EXT_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#define PY_ARRAY_UNIQUE_SYMBOL reconf_ext_ARRAY_API
#ifndef RECONF_EXT_MODULE_C
#define NO_IMPORT_ARRAY
#endif
#include <numpy/arrayobject.h>

#include "reconf/reconf.h"

/* The largest scenario text read, as the applications read (1 MiB). */
#define EXT_MAX_SCENARIO_BYTES (1u << 20)

/* --- Errors (module.c) --- */

/* reconf.Error (RuntimeError): a failure while running (solver, memory);
 * reconf.InputError (Error and ValueError): input the library refused. */
extern PyObject *ext_error;
extern PyObject *ext_input_error;

/* Raise InputError for RC_E_INVALID_ARG, RC_E_PARSE, RC_E_UNKNOWN_KEY,
 * RC_E_NOT_FOUND and RC_E_SIZE_MISMATCH, else Error, with the message
 * "what: detail" (detail: rc_strerror(st) when NULL or empty) and the
 * attributes status (the code's name, "RC_E_PARSE") and code (its value).
 * Returns NULL. */
PyObject *ext_raise(rc_status_t st, const char *what, const char *detail);

/* The same, but always InputError: for a status that is the caller's doing
 * here (an arena too small for the settings given). */
PyObject *ext_raise_input(rc_status_t st, const char *what, const char *detail);

/* --- Random generators (module.c) --- */

typedef struct {
  PyObject_HEAD
  rc_rng_t rng;
} ext_rng_t;

extern PyTypeObject ext_rng_type;

/* A seed: an int from 0 to 2^64 - 1. -1 with an exception set otherwise. */
int ext_seed_arg(PyObject *arg, uint64_t *seed);

/* The generator an `rng` argument names: an int seeds `local` (0 to 2^64 - 1)
 * and *out points at it, as does NULL (not given: seed 1); an Rng gives its
 * own state (its draws advance it). -1 with an exception set otherwise. */
int ext_rng_arg(PyObject *arg, rc_rng_t *local, rc_rng_t **out);

/* A particle_set keyword: NULL gives "random"; a str "random" or "sobol"
 * (rc_particle_set_parse). -1 with ValueError otherwise. */
int ext_particle_set_arg(PyObject *arg, rc_particle_set_t *out);

/* --- Kinds written in Python (kinds.c) --- */

/* reconf.KindError (Error): a Python kind's code failed. */
extern PyObject *ext_kind_error;

/* reconf.KindTable: the C table of a reconf.Kind, its functions calling
 * the kind's methods. */
typedef struct ext_kind ext_kind_t;
extern PyTypeObject ext_kind_type;

/* The table of a made KindTable, or NULL. */
const rc_kind_t *ext_kind_table(PyObject *table);

/* Forget the errors the tables of `kinds` (a tuple of KindTable, or NULL)
 * kept; call before running the library with them. */
void ext_kinds_reset(PyObject *kinds);

/* After the library returned: when a table kept an error, raise it (in
 * place of any exception set) and return -1; else 0. */
int ext_kinds_raise(PyObject *kinds);

/* --- Scenarios (scenario.c) --- */

typedef struct {
  PyObject_HEAD
  rc_scenario_t *scenario;
  rc_mission_t mission;
  PyObject *path;  /* str: where it came from ("<reference>", a file, "<text>") */
  PyObject *kinds; /* tuple of KindTable the scenario was parsed with (they must outlive it) */
} ext_scenario_t;

/* Reset, and after the library returned raise, the errors of the
 * scenario's Python kinds (ext_kinds_reset, ext_kinds_raise). */
#define EXT_KINDS_RESET(sc) ext_kinds_reset((sc)->kinds)
#define EXT_KINDS_RAISE(sc) ext_kinds_raise((sc)->kinds)

extern PyTypeObject ext_scenario_type;

/* The system of a Scenario argument, or NULL with TypeError set. */
ext_scenario_t *ext_scenario_arg(PyObject *arg);

/* A configuration argument: an index into the list or a name ("E1+E2/M2").
 * With allow_none, None gives -1. -1 with an exception set otherwise. */
int ext_configuration_arg(const rc_system_t *sys, PyObject *arg, int allow_none, int *out);

/* A mission step argument: 0 .. steps - 1. */
int ext_step_arg(const rc_mission_t *mission, PyObject *arg, size_t *out);

/* A reading: state_dim numbers into `reading` (their range is the caller's
 * to check); -1 with reconf.Error set otherwise. */
int ext_reading_arg(const rc_system_t *sys, PyObject *arg, double *reading);

/* --- Particle sets (particles.c) --- */

typedef struct {
  PyObject_HEAD
  PyObject *states;  /* float64 (state_dim, n), read-only */
  PyObject *params;  /* float64 (param_dim, n), read-only */
  PyObject *weights; /* float64 (n,), read-only, sums to 1 */
} ext_particles_t;

extern PyTypeObject ext_particles_type;

/* A set that owns its memory. */
typedef struct {
  void *mem;
  rc_particles_t set;
} ext_set_t;

/* Lay out an empty set of `capacity` particles of `sys`. -1 with
 * MemoryError set on failure. */
int ext_set_alloc(ext_set_t *out, const rc_system_t *sys, size_t capacity);
void ext_set_free(ext_set_t *set);

/* Copy a Particles argument into a new set for `sys`, checked: its
 * dimensions must be the system's, 1..RC_MAX_PARTICLES particles, every
 * state and parameter finite and >= 0 (rc_particles_check_rows), weights
 * finite, >= 0, with a positive sum (normalised to 1). -1 with
 * InputError (TypeError for a non-Particles) on failure. */
int ext_set_from_arg(const rc_system_t *sys, PyObject *arg, ext_set_t *out);

/* A new Particles holding a copy of the used entries of `set`. */
PyObject *ext_particles_from_set(const rc_particles_t *set);

/* --- Settings from keyword arguments (settings.c) --- */

/* Everything plan() and simulate() may be told about the planner: the
 * library's rc_planner_config_t and how the planner is run (reconf-sim's
 * --threads, --memory-mib, --rollout-integrator, --rk4-substeps). */
typedef struct {
  rc_planner_config_t cfg;
  unsigned threads;
  double memory_mib;
  int integrator; /* rc_integrator_kind_t */
  unsigned rk4_substeps;
} ext_planner_settings_t;

/* The defaults for a root of `particles` particles (rc_planner_config_default
 * and reconf-sim's), then every setting present in `kwargs` (may be NULL),
 * popped from it; checked with rc_planner_config_check. -1 with an
 * exception set for a bad value. */
int ext_planner_settings(PyObject *kwargs, size_t particles, ext_planner_settings_t *out);

/* Monitor settings (move_scale, moves; the reading noise is each unit's
 * scenario key): the
 * library's defaults, then those present in `kwargs`, popped. */
int ext_monitor_params(PyObject *kwargs, rc_monitor_params_t *out);

/* Non-zero when the settings' names are in the order of the library's enums. */
int ext_settings_agree(void);

/* planner_defaults(particles=100) and monitor_defaults(): dicts. */
PyObject *ext_planner_defaults(PyObject *self, PyObject *args, PyObject *kwargs);
PyObject *ext_monitor_defaults(PyObject *self, PyObject *unused);

/* --- The planner (planning.c) --- */

typedef struct {
  void *arena;
  rc_parallel_t *par;
} ext_planner_t;

/* Reserve the arena and create the root-parallel planner for `sys`. -1 with
 * InputError (settings the arena cannot hold) or MemoryError set. */
int ext_planner_open(ext_planner_t *ep, const ext_planner_settings_t *s, const rc_system_t *sys);
void ext_planner_close(ext_planner_t *ep);

/* A list of the names of `n` configurations, "none" for -1. */
PyObject *ext_configuration_names(const rc_system_t *sys, const int *configs, size_t n);

/* A plan as plan() returns it: chosen, configurations (names), indices,
 * predicted_risk, predicted_summed_risk, predicted_success,
 * predicted_steps_met, predicted_loss, tree_depth, search_return, stats
 * (every rc_planner_stats_t field). */
PyObject *ext_plan_dict(const rc_system_t *sys, const rc_plan_t *plan);

PyObject *ext_plan(PyObject *self, PyObject *args, PyObject *kwargs);     /* planning.c */
PyObject *ext_simulate(PyObject *self, PyObject *args, PyObject *kwargs); /* simulate.c */
extern PyTypeObject ext_filter_type;                                      /* filter.c */

/* Non-zero when `kwargs` (may be NULL) still holds a key; raises TypeError
 * naming it ("plan() got an unexpected keyword argument 'x'"). */
int ext_unexpected_kwargs(const char *function, PyObject *kwargs);

/* Pop `key` from `kwargs` (may be NULL): a new reference, or NULL (no
 * exception) when it is not there. */
PyObject *ext_pop(PyObject *kwargs, const char *key);

#endif
