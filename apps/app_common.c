#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include "app_common.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

double app_monotonic_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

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
  FILE *f = fopen(path, "rb");
  if (f == NULL) {
    *why = strerror(errno);
    return NULL;
  }
  char *buf = malloc(max_bytes + 1);
  size_t n = buf ? fread(buf, 1, max_bytes + 1, f) : 0;
  int failed = buf == NULL || ferror(f);
  fclose(f);
  if (failed) {
    *why = buf ? "read error (is it a directory?)" : "out of memory";
    free(buf);
    return NULL;
  }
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
  return sys->group[sys->unit[u].group].kind == RC_KIND_BOOST_LEAK ? "leak_area_m2"
                                                                    : "eccentricity";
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
