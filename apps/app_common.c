#define _POSIX_C_SOURCE 200809L /* O_CLOEXEC */

#include "app_common.h"

#include <errno.h>
#include <fcntl.h>
#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "reconf/clock.h"

double app_monotonic_s(void) { return rc_clock_now_s(NULL); }

int app_parse_u64(const char *text, uint64_t min, uint64_t max, uint64_t *out, const char **why) {
  if (text == NULL || *text == '\0' || *text == '-' || *text == '+' || *text == ' ') {
    *why = "expected an unsigned integer";
    return -1;
  }
  errno = 0;
  char *end = NULL;
  unsigned long long v = strtoull(text, &end, 10);
  if (*end != '\0') {
    *why = "expected an unsigned integer";
    return -1;
  }
  if (errno == ERANGE || v < min || v > max) {
    *why = "out of range";
    return -1;
  }
  *out = (uint64_t)v;
  return 0;
}

int app_parse_double(const char *text, double min, double max, double *out, const char **why) {
  if (text == NULL || *text == '\0') {
    *why = "expected a number";
    return -1;
  }
  char *end = NULL;
  double v = strtod(text, &end);
  if (*end != '\0' || end == text) {
    *why = "expected a number";
    return -1;
  }
  if (!isfinite(v)) {
    *why = "NaN and infinity are not allowed";
    return -1;
  }
  if (v < min || v > max) {
    *why = "out of range";
    return -1;
  }
  *out = v;
  return 0;
}

char *app_read_file(const char *path, size_t max_bytes, const char **why) {
  /* O_NONBLOCK: opening a FIFO without a writer must not wait for one. */
  const int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    *why = strerror(errno);
    return NULL;
  }
  struct stat st;
  if (fstat(fd, &st) != 0) {
    *why = strerror(errno);
    close(fd);
    return NULL;
  }
  if (!S_ISREG(st.st_mode)) {
    *why = S_ISDIR(st.st_mode) ? "is a directory, not a regular file"
                               : "not a regular file (a FIFO, device or socket)";
    close(fd);
    return NULL;
  }
  if (st.st_size < 0 || (uintmax_t)st.st_size > max_bytes) {
    *why = "file too large";
    close(fd);
    return NULL;
  }
  char *buf = malloc(max_bytes + 1);
  if (buf == NULL) {
    *why = "out of memory";
    close(fd);
    return NULL;
  }
  size_t n = 0;
  for (;;) { /* to the end, even if the file grew since fstat */
    const ssize_t got = read(fd, buf + n, max_bytes + 1 - n);
    if (got < 0 && errno == EINTR) {
      continue;
    }
    if (got < 0) {
      *why = strerror(errno);
      free(buf);
      close(fd);
      return NULL;
    }
    n += (size_t)got;
    if (got == 0 || n > max_bytes) {
      break;
    }
  }
  close(fd);
  if (n > max_bytes) {
    *why = "file too large";
    free(buf);
    return NULL;
  }
  if (memchr(buf, '\0', n) != NULL) {
    *why = "file contains NUL bytes (not a text file)";
    free(buf);
    return NULL;
  }
  buf[n] = '\0';
  return buf;
}

int app_stdout_status(const char *prog, int rc) {
  errno = 0;
  const int failed = fflush(stdout) != 0 || ferror(stdout);
  if (failed) {
    const int err = errno;
    fprintf(stderr, "%s: cannot write to standard output: %s\n", prog,
            err ? strerror(err) : "write error");
    clearerr(stdout);
    return rc == 0 ? APP_EXIT_FAILURE : rc;
  }
  return rc;
}

int app_list_has_empty_entry(const char *list) {
  const size_t n = strlen(list);
  return n == 0 || list[0] == ',' || list[n - 1] == ',' || strstr(list, ",,") != NULL;
}

int app_stdout_failed(void) { return ferror(stdout) != 0; }

/* --- INI files with every key at most once --- */

#define INI_KEYS_MAX 256
#define INI_NAME_MAX 64

typedef struct {
  app_ini_handler_fn handler;
  void *user;
  size_t seen;
  char section[INI_KEYS_MAX][INI_NAME_MAX];
  char key[INI_KEYS_MAX][INI_NAME_MAX];
  const char *problem; /* why the wrapper stopped: "given twice", ... */
  char bad_section[INI_NAME_MAX], bad_key[INI_NAME_MAX];
} unique_ctx_t;

static int unique_entry(void *user, const char *section, const char *name, const char *value) {
  unique_ctx_t *u = user;
  if (u->problem) {
    return 1; /* the first error only; inih reports its line */
  }
  for (size_t i = 0; i < u->seen; i++) {
    if (strcmp(u->section[i], section) == 0 && strcmp(u->key[i], name) == 0) {
      u->problem = "key given twice";
      break;
    }
  }
  if (!u->problem && (strlen(section) >= INI_NAME_MAX || strlen(name) >= INI_NAME_MAX)) {
    u->problem = "section or key name too long";
  }
  if (!u->problem && u->seen == INI_KEYS_MAX) {
    u->problem = "too many keys";
  }
  if (u->problem) {
    snprintf(u->bad_section, sizeof u->bad_section, "%s", section);
    snprintf(u->bad_key, sizeof u->bad_key, "%s", name);
    return 0;
  }
  snprintf(u->section[u->seen], INI_NAME_MAX, "%s", section);
  snprintf(u->key[u->seen], INI_NAME_MAX, "%s", name);
  u->seen++;
  return u->handler(u->user, section, name, value);
}

int app_ini_parse_unique(const char *prog, const char *path, const char *text,
                         app_ini_handler_fn handler, void *user, int *reported) {
  *reported = 0;
  unique_ctx_t *u = calloc(1, sizeof *u);
  if (u == NULL) {
    fprintf(stderr, "%s: out of memory\n", prog);
    *reported = 1;
    return -1;
  }
  u->handler = handler;
  u->user = user;
  const int line = ini_parse_string(text, unique_entry, u);
  if (u->problem) {
    fprintf(stderr, "%s: %s:%d: [%s] %s: %s\n", prog, path, line, u->bad_section, u->bad_key,
            u->problem);
    *reported = 1;
  }
  free(u);
  return line;
}

int app_load_scenario(const char *prog, const char *path, rc_scenario_t *scenario) {
  rc_scenario_default(scenario);
  if (path == NULL) {
    return 0;
  }
  const char *why = NULL;
  char *text = app_read_file(path, 1u << 20, &why);
  if (text == NULL) {
    fprintf(stderr, "%s: %s: cannot read scenario: %s\n", prog, path, why);
    return -1;
  }
  rc_scenario_error_t err;
  rc_status_t st = rc_scenario_parse(scenario, text, &err);
  free(text);
  if (st != RC_OK) {
    fprintf(stderr, "%s: %s", prog, path);
    if (err.line > 0) {
      fprintf(stderr, ":%d", err.line);
    }
    if (err.section[0] || err.key[0]) {
      fprintf(stderr, ": [%s]%s%s", err.section, err.key[0] ? " " : "", err.key);
    }
    fprintf(stderr, ": %s\n", err.message);
    return -1;
  }
  return 0;
}

int app_scenario_is_reference(const rc_scenario_t *scenario) {
  rc_scenario_t *ref = malloc(sizeof *ref);
  if (ref == NULL) {
    return 0;
  }
  rc_scenario_default(ref);
  const int same = scenario->steps == ref->steps &&
                   memcmp(scenario->speed_mps, ref->speed_mps,
                          scenario->steps * sizeof(double)) == 0 &&
                   memcmp(&scenario->vessel, &ref->vessel, sizeof ref->vessel) == 0 &&
                   rc_system_fingerprint(&scenario->system) == rc_system_fingerprint(&ref->system);
  free(ref);
  return same;
}

const char *app_configuration_name(const rc_system_t *sys, int c, char *buf, size_t size) {
  if (c < 0 || (size_t)c >= sys->configurations) {
    snprintf(buf, size, "none");
    return buf;
  }
  return rc_system_configuration_name(sys, (size_t)c, buf, size);
}

const char *app_unit_state_name(const rc_system_t *sys, size_t u) {
  return rc_system_unit_kind(sys, u)->state[0].label; /* its first, the one shown */
}

/* The least arena a thread needs for `cfg` on `sys` (a workspace is made to
 * ask the planner; 0 if that fails). */
static size_t min_thread_bytes(const rc_planner_config_t *cfg, const rc_system_t *sys) {
  rc_powerchain_t *pc = rc_powerchain_create(sys, cfg->particles);
  if (pc == NULL) {
    return 0;
  }
  rc_model_t model = rc_powerchain_model(pc);
  size_t bytes = rc_planner_min_bytes(cfg, &model);
  rc_powerchain_destroy(pc);
  return bytes;
}

int app_planner_open(app_planner_t *ap, const char *prog, const rc_scenario_t *scenario,
                     const rc_planner_config_t *cfg, rc_integrator_kind_t rollout_integrator,
                     unsigned rk4_substeps, double memory_mib, unsigned threads) {
  memset(ap, 0, sizeof *ap);
  ap->arena_bytes = (size_t)(memory_mib * 1024.0 * 1024.0);
  ap->arena = malloc(ap->arena_bytes);
  ap->plan = malloc(sizeof *ap->plan);
  if (ap->arena == NULL || ap->plan == NULL) {
    fprintf(stderr, "%s: cannot reserve a %.1f MiB planner arena\n", prog, memory_mib);
    return APP_EXIT_FAILURE;
  }
  rc_status_t st = RC_OK;
  ap->planner = rc_parallel_create(cfg, threads, &scenario->system, rollout_integrator,
                                   rk4_substeps, ap->arena, ap->arena_bytes, &st);
  if (ap->planner == NULL) {
    fprintf(stderr,
            "%s: --memory-mib %g with %u thread%s: %s (each thread needs at least %zu bytes)\n",
            prog, memory_mib, threads, threads == 1 ? "" : "s", rc_strerror(st),
            min_thread_bytes(cfg, &scenario->system));
    return APP_EXIT_USAGE;
  }
  return 0;
}

rc_status_t app_planner_plan(app_planner_t *ap, const rc_particles_t *root,
                             const rc_mission_t *mission, size_t step, int previous,
                             rc_rng_t *rng) {
  return rc_parallel_plan(ap->planner, root, mission, step, previous, rng, ap->plan);
}

void app_planner_close(app_planner_t *ap) {
  rc_parallel_destroy(ap->planner);
  free(ap->arena);
  free(ap->plan);
  memset(ap, 0, sizeof *ap);
}

const char *const app_objective_names[RC_OBJECTIVES + 1] = {
    "summed-risk", "mission-success", "time-to-shortfall", "success-then-time",
    "success-then-steps", NULL};

int app_objective_names_agree(void) {
  for (int i = 0; i < RC_OBJECTIVES; i++) {
    rc_objective_t o;
    if (app_objective_names[i] == NULL || rc_objective_parse(app_objective_names[i], &o) != RC_OK ||
        (int)o != i) {
      return 0;
    }
  }
  return app_objective_names[RC_OBJECTIVES] == NULL;
}
