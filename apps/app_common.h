/* Helpers shared by the command-line applications: strict number parsing,
 * whole-file reading, scenario loading, names, and the planner with its
 * arena. The option tables are in app_options.h. */
#ifndef RECONF_APP_COMMON_H
#define RECONF_APP_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/reconf.h"

/* The objectives' names for an APP_OPT_CHOICE option, in the order of
 * rc_objective_t (app_objective_names_agree checks it against the library). */
extern const char *const app_objective_names[RC_OBJECTIVES + 1];

/* Non-zero when app_objective_names matches rc_objective_parse. */
int app_objective_names_agree(void);

/* Exit status for bad input (flags, files, values). */
#define APP_EXIT_USAGE 2
/* Exit status for a failure while running (solver, I/O). */
#define APP_EXIT_FAILURE 1

/* Seconds on the monotonic clock (for timing and timeouts). */
double app_monotonic_s(void);

/* Parse a whole unsigned decimal integer in [min, max]. 0 on success, -1 with
 * a message in `why` otherwise. */
int app_parse_u64(const char *text, uint64_t min, uint64_t max, uint64_t *out, const char **why);

/* Parse a whole finite double in [min, max]. */
int app_parse_double(const char *text, double min, double max, double *out, const char **why);

/* Read the whole file into a NUL-terminated buffer from malloc (at most
 * `max_bytes`). Only a regular file is read: a FIFO, device, socket or
 * directory is refused without blocking (it is opened with O_NONBLOCK and
 * checked with fstat). NULL with errno-style message in `why` on failure. */
char *app_read_file(const char *path, size_t max_bytes, const char **why);

/* At exit: flush stdout; if that or any earlier write to it failed (a full
 * disk, a closed pipe, >/dev/full) print one line on stderr and return
 * APP_EXIT_FAILURE if rc was 0; else return rc. Use as
 * `return app_stdout_status(prog, rc);` at the end of main. */
int app_stdout_status(const char *prog, int rc);

/* Non-zero when the comma-separated `list` has an empty entry: "", "1,",
 * ",1", "1,,2" (strtok would skip it silently). */
int app_list_has_empty_entry(const char *list);

/* Non-zero once a write to stdout has failed (to stop a long run early). */
int app_stdout_failed(void);

/* An inih handler (section, key, value); non-zero to go on. */
typedef int (*app_ini_handler_fn)(void *user, const char *section, const char *name,
                                  const char *value);

/* ini_parse_string(text, handler, user), but a key may be given at most
 * once per section, even when the section appears twice (a duplicate,
 * including an indented continuation line, stops the parse before the
 * handler sees it). Returns what ini_parse_string returns (0, or the line
 * of the first error; -1 out of memory). When this function reported the
 * error itself ("prog: path:LINE: [section] key: key given twice" on
 * stderr), *reported is set to 1, else 0. */
int app_ini_parse_unique(const char *prog, const char *path, const char *text,
                         app_ini_handler_fn handler, void *user, int *reported);

/* Load the default scenario with `path` (may be NULL) applied on top. On
 * error print "prog: path:line: [section] key: message" and return -1. */
int app_load_scenario(const char *prog, const char *path, rc_scenario_t *scenario);

/* Non-zero when `scenario` is the built-in reference scenario (the same
 * vessel, mission and system, whether built in or spelt out in a file). */
int app_scenario_is_reference(const rc_scenario_t *scenario);

/* The name of configuration `c` of `sys` into buf, or "none" for -1. */
const char *app_configuration_name(const rc_system_t *sys, int c, char *buf, size_t size);

/* The name of the state of unit `u`: "leak_area_m2" (boost_leak) or
 * "eccentricity". */
const char *app_unit_state_name(const rc_system_t *sys, size_t u);

/* A planner with its arena and answer buffer: the root-parallel planner of
 * reconf/parallel.h, which is exactly the single planner with one thread and
 * creates its own CVODE workspaces. */
typedef struct {
  void *arena;
  size_t arena_bytes;
  rc_parallel_t *planner;
  rc_plan_t *plan;
} app_planner_t;

/* Reserve and create it. On error print why (prefixed with prog) and return
 * APP_EXIT_USAGE for settings the arena cannot hold, APP_EXIT_FAILURE when
 * memory is short; *ap is then still safe to close. */
int app_planner_open(app_planner_t *ap, const char *prog, const rc_scenario_t *scenario,
                     const rc_planner_config_t *cfg, rc_integrator_kind_t rollout_integrator,
                     unsigned rk4_substeps, double memory_mib, unsigned threads);

/* rc_parallel_plan into ap->plan. */
rc_status_t app_planner_plan(app_planner_t *ap, const rc_particles_t *root,
                             const rc_mission_t *mission, size_t step, int previous,
                             rc_rng_t *rng);

void app_planner_close(app_planner_t *ap);

#endif
