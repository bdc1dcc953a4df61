/* Reading the plan-quality suite: index.csv, references.csv, problems. */
#define _POSIX_C_SOURCE 200809L /* strtok_r */
#include "suite.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "app_common.h"

#define MAX_CSV_BYTES (1u << 20)
#define MAX_FIELDS 8

static int name_ok(const char *s) {
  size_t len = strlen(s);
  if (len == 0 || len >= SUITE_NAME_MAX) {
    return 0;
  }
  for (size_t k = 0; k < len; k++) {
    const char ch = s[k];
    if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
          ch == '_' || ch == '-' || ch == '.')) {
      return 0;
    }
  }
  return s[0] != '.';
}

/* Split one line at commas into at most MAX_FIELDS fields (in place). */
static size_t split_fields(char *line, char **field) {
  size_t n = 0;
  char *p = line;
  while (n < MAX_FIELDS) {
    field[n++] = p;
    char *comma = strchr(p, ',');
    if (comma == NULL) {
      break;
    }
    *comma = '\0';
    p = comma + 1;
  }
  return strchr(p, ',') ? MAX_FIELDS + 1 : n;
}

typedef int (*row_fn)(void *ctx, char **field, size_t fields, char *why, size_t why_size);

/* Read a CSV file whose first line is `header`, calling fn per row. */
static int read_csv(const char *prog, const char *path, const char *header, void *ctx,
                    row_fn fn) {
  const char *why_read;
  char *text = app_read_file(path, MAX_CSV_BYTES, &why_read);
  if (text == NULL) {
    fprintf(stderr, "%s: %s: %s\n", prog, path, why_read);
    return -1;
  }
  int rc = 0, line_no = 0;
  char *save = NULL;
  for (char *line = strtok_r(text, "\n", &save); line && rc == 0;
       line = strtok_r(NULL, "\n", &save)) {
    line_no++;
    size_t len = strlen(line);
    if (len && line[len - 1] == '\r') {
      line[--len] = '\0';
    }
    char why[200] = "";
    if (line_no == 1) {
      if (strcmp(line, header) != 0) {
        snprintf(why, sizeof why, "the first line must be \"%s\"", header);
        rc = -1;
      }
    } else {
      char *field[MAX_FIELDS];
      const size_t fields = split_fields(line, field);
      rc = fields > MAX_FIELDS ? (snprintf(why, sizeof why, "too many fields"), -1)
                               : fn(ctx, field, fields, why, sizeof why);
    }
    if (rc != 0) {
      fprintf(stderr, "%s: %s:%d: %s\n", prog, path, line_no, why);
    }
  }
  if (rc == 0 && line_no == 0) {
    fprintf(stderr, "%s: %s: empty file\n", prog, path);
    rc = -1;
  }
  free(text);
  return rc;
}

static int find_problem(const suite_t *s, const char *name) {
  for (size_t k = 0; k < s->count; k++) {
    if (strcmp(s->problem[k].name, name) == 0) {
      return (int)k;
    }
  }
  return -1;
}

static int index_row(void *ctx, char **field, size_t fields, char *why, size_t why_size) {
  suite_t *s = ctx;
  const char *reason;
  uint64_t seed;
  if (fields != 6) {
    snprintf(why, why_size, "expected 6 fields (problem,seed,split,system,profile,steps)");
    return -1;
  }
  if (!name_ok(field[0])) {
    snprintf(why, why_size, "problem name \"%.40s\": 1 to %d letters, digits, '_', '-', '.'",
             field[0], SUITE_NAME_MAX - 1);
    return -1;
  }
  if (find_problem(s, field[0]) >= 0) {
    snprintf(why, why_size, "problem %s listed twice", field[0]);
    return -1;
  }
  if (app_parse_u64(field[1], 0, UINT64_MAX, &seed, &reason) != 0) {
    snprintf(why, why_size, "seed: %s", reason);
    return -1;
  }
  if (strcmp(field[2], "tune") != 0 && strcmp(field[2], "held_out") != 0) {
    snprintf(why, why_size, "split must be tune or held_out");
    return -1;
  }
  if (s->count == SUITE_MAX_PROBLEMS) {
    snprintf(why, why_size, "more than %d problems", SUITE_MAX_PROBLEMS);
    return -1;
  }
  suite_problem_t *p = &s->problem[s->count++];
  memset(p, 0, sizeof *p);
  snprintf(p->name, sizeof p->name, "%s", field[0]);
  p->seed = seed;
  p->held_out = strcmp(field[2], "held_out") == 0;
  return 0;
}

/* The reference rows: problem,particles,value,lower_bound,proven,method,plan.
 * The plan is checked against the problem's system when it is loaded. */

/* Check one row of the references format into *r (plan text unparsed). */
static int parse_reference(const suite_t *s, char **field, size_t fields, int *problem,
                           suite_reference_t *r, char *why, size_t why_size) {
  const char *reason;
  uint64_t particles, proven;
  double value, bound;
  if (fields != 7) {
    snprintf(why, why_size,
             "expected 7 fields (problem,particles,value,lower_bound,proven,method,plan)");
    return -1;
  }
  const int k = find_problem(s, field[0]);
  if (k < 0) {
    snprintf(why, why_size, "problem \"%.40s\" is not in index.csv", field[0]);
    return -1;
  }
  *problem = k;
  if (app_parse_u64(field[1], 1, RC_MAX_PARTICLES, &particles, &reason) != 0 ||
      app_parse_double(field[2], 0.0, RC_MAX_STEPS, &value, &reason) != 0 ||
      app_parse_double(field[3], 0.0, RC_MAX_STEPS, &bound, &reason) != 0 ||
      app_parse_u64(field[4], 0, 1, &proven, &reason) != 0) {
    snprintf(why, why_size, "particles, value, lower_bound or proven: %s", reason);
    return -1;
  }
  if (bound > value + 1e-9 || (proven && bound < value - 1e-9)) {
    snprintf(why, why_size, "lower_bound must be at most value, and equal it when proven");
    return -1;
  }
  if (!name_ok(field[5]) || strlen(field[5]) >= sizeof r->method) {
    snprintf(why, why_size, "method: a short name");
    return -1;
  }
  if (strlen(field[6]) >= sizeof r->plan_text) {
    snprintf(why, why_size, "plan too long");
    return -1;
  }
  memset(r, 0, sizeof *r);
  r->known = 1;
  r->particles = (size_t)particles;
  r->value = value;
  r->lower_bound = bound;
  r->proven = (int)proven;
  snprintf(r->method, sizeof r->method, "%s", field[5]);
  snprintf(r->plan_text, sizeof r->plan_text, "%s", field[6]);
  return 0;
}

static int reference_row(void *ctx, char **field, size_t fields, char *why, size_t why_size) {
  suite_t *s = ctx;
  suite_reference_t r;
  int k;
  if (parse_reference(s, field, fields, &k, &r, why, why_size) != 0) {
    return -1;
  }
  if (s->problem[k].reference.known) {
    snprintf(why, why_size, "problem %s has two references", field[0]);
    return -1;
  }
  s->problem[k].reference = r;
  return 0;
}

typedef struct {
  const suite_t *s;
  suite_plan_fn fn;
  void *user;
} plans_ctx_t;

static int plan_row(void *ctx, char **field, size_t fields, char *why, size_t why_size) {
  plans_ctx_t *c = ctx;
  suite_reference_t r;
  int k;
  if (parse_reference(c->s, field, fields, &k, &r, why, why_size) != 0) {
    return -1;
  }
  return c->fn(c->user, (size_t)k, &r) == 0 ? 0 : (snprintf(why, why_size, "too many plans"), -1);
}

int suite_read_plans(const char *prog, const char *path, const suite_t *s, suite_plan_fn fn,
                     void *user) {
  plans_ctx_t ctx = {s, fn, user};
  return read_csv(prog, path, "problem,particles,value,lower_bound,proven,method,plan", &ctx,
                  plan_row);
}

int suite_read(const char *prog, const char *dir, suite_t *s) {
  memset(s, 0, sizeof *s);
  if (strlen(dir) >= sizeof s->dir - 64) {
    fprintf(stderr, "%s: suite directory name too long\n", prog);
    return -1;
  }
  snprintf(s->dir, sizeof s->dir, "%s", dir);
  char path[sizeof s->dir + 32];
  snprintf(path, sizeof path, "%s/index.csv", dir);
  if (read_csv(prog, path, "problem,seed,split,system,profile,steps", s, index_row) != 0) {
    return -1;
  }
  if (s->count == 0) {
    fprintf(stderr, "%s: %s: no problems\n", prog, path);
    return -1;
  }
  snprintf(path, sizeof path, "%s/references.csv", dir);
  struct stat st;
  if (stat(path, &st) != 0) {
    return errno == ENOENT ? 0 : (fprintf(stderr, "%s: %s: %s\n", prog, path, strerror(errno)), -1);
  }
  return read_csv(prog, path, "problem,particles,value,lower_bound,proven,method,plan", s,
                  reference_row);
}

int suite_parse_plan(const rc_system_t *sys, const char *text, int *plan, size_t steps,
                     char *why, size_t why_size) {
  char buf[sizeof((suite_reference_t *)0)->plan_text];
  if (strlen(text) >= sizeof buf) {
    snprintf(why, why_size, "plan too long");
    return -1;
  }
  snprintf(buf, sizeof buf, "%s", text);
  size_t k = 0;
  char *save = NULL;
  for (char *tok = strtok_r(buf, " ", &save); tok; tok = strtok_r(NULL, " ", &save)) {
    if (k == steps) {
      snprintf(why, why_size, "plan longer than the mission's %zu steps", steps);
      return -1;
    }
    if (strcmp(tok, "-") == 0) {
      plan[k++] = -1;
      continue;
    }
    if (rc_system_configuration_parse(sys, tok, &plan[k]) != RC_OK) {
      snprintf(why, why_size, "step %zu: \"%.40s\" is not a configuration of the system", k + 1,
               tok);
      return -1;
    }
    k++;
  }
  if (k != steps) {
    snprintf(why, why_size, "plan has %zu steps, the mission %zu", k, steps);
    return -1;
  }
  return 0;
}

void suite_format_plan(const rc_system_t *sys, const int *plan, size_t steps, char *buf,
                       size_t size) {
  size_t used = 0;
  buf[0] = '\0';
  for (size_t t = 0; t < steps && used + 1 < size; t++) {
    char name[RC_CONFIGURATION_NAME_MAX];
    const char *text = plan[t] < 0 ? "-"
                                   : rc_system_configuration_name(sys, (size_t)plan[t], name,
                                                                  sizeof name);
    used += (size_t)snprintf(buf + used, size - used, "%s%s", t ? " " : "", text);
  }
}

int suite_case_open(const char *prog, suite_t *s, size_t k, size_t particles,
                    suite_case_t *c) {
  memset(c, 0, sizeof *c);
  char path[sizeof s->dir + SUITE_NAME_MAX + 8];
  snprintf(path, sizeof path, "%s/%s.ini", s->dir, s->problem[k].name);
  if (app_load_scenario(prog, path, &c->scenario) != 0) {
    return APP_EXIT_USAGE;
  }
  if (rc_scenario_mission(&c->scenario, &c->mission) != RC_OK) {
    fprintf(stderr, "%s: %s: the mission cannot be built\n", prog, path);
    return APP_EXIT_USAGE;
  }
  rc_rng_t rng;
  rc_rng_seed(&rng, s->problem[k].seed);
  c->particles = particles;
  rc_status_t st = eval_set_alloc(&c->scenario.system, particles, &c->root);
  st = st ? st : rc_particles_sample_prior(&c->root.p, particles, &c->scenario.system, &rng);
  if (st != RC_OK) {
    fprintf(stderr, "%s: %s: root particles: %s\n", prog, path, rc_strerror(st));
    return APP_EXIT_FAILURE;
  }
  suite_reference_t *r = &s->problem[k].reference;
  if (r->known) {
    char why[200];
    r->steps = c->mission.steps;
    if (suite_parse_plan(&c->scenario.system, r->plan_text, r->plan, r->steps, why,
                         sizeof why) != 0) {
      fprintf(stderr, "%s: %s/references.csv: %s: %s\n", prog, s->dir, s->problem[k].name, why);
      return APP_EXIT_USAGE;
    }
  }
  return 0;
}

void suite_case_close(suite_case_t *c) { eval_set_free(&c->root); }
