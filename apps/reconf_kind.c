/* reconf-kind: one unit of a kind over a load profile, as CSV (docs/kinds.md,
 * "Tracing one unit"). The trace the agreement tests compare with a
 * reference implementation of the same model (tests/python/test_progpy_*).
 *
 * 1. The unit starts at its kind's defaults; each --set KEY=VALUE is set
 *    and checked as a scenario's group section would (the key's range and
 *    limits), then the kind's checks across keys and its model check over
 *    the profile (rc_scenario_set_kind_key, rc_scenario_check_kind_unit).
 * 2. Its parameters are its priors' means unless --param LABEL=VALUE.
 * 3. Each load is one mission step of the running unit: the kind's
 *    vectorised step over --particles identical particles (each must give
 *    the same state), or its point_step with --point. As in the power chain,
 *    a unit that has failed carries nothing (load and fraction 0).
 * 4. Row 0 is the initial state, then one row per step: the load carried,
 *    the state, the capacity, whether it has failed, its wear. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app_common.h"
#include "app_options.h"
#include "reconf/reconf.h"

static const char *const prog = "reconf-kind";

#define MAX_SETTINGS 64
#define MAX_LOADS 1000000
#define MAX_LOADS_FILE_BYTES (64u << 20)

typedef struct {
  app_shared_options_t shared; /* unused: the table's shared entries are not listed */
  const char *kind;
  const char *set[MAX_SETTINGS];
  size_t sets;
  const char *param[MAX_SETTINGS];
  size_t params;
  const char *loads;
  const char *loads_file;
  double fraction;
  int point;
  size_t particles;
} options_t;

#define OPT(field) offsetof(options_t, field)

/* A repeatable KEY=VALUE option: appended to a list of the options. */
static int add_setting(const char *text, const char **list, size_t *count, char *why,
                       size_t why_size) {
  const char *eq = strchr(text, '=');
  if (eq == NULL || eq == text || eq[1] == '\0') {
    snprintf(why, why_size, "expected NAME=VALUE");
    return -1;
  }
  if (*count >= MAX_SETTINGS) {
    snprintf(why, why_size, "more than %d given", MAX_SETTINGS);
    return -1;
  }
  list[(*count)++] = text;
  return 0;
}

static int parse_set(const char *text, void *options, char *why, size_t why_size) {
  options_t *o = options;
  return add_setting(text, o->set, &o->sets, why, why_size);
}

static int parse_param(const char *text, void *options, char *why, size_t why_size) {
  options_t *o = options;
  return add_setting(text, o->param, &o->params, why, why_size);
}

static const app_option_t option_table[] = {
    {.name = "kind", .metavar = "NAME", .kind = APP_OPT_STRING, .offset = OPT(kind),
     .help = "the unit's kind (reconf-sim --kind-keys lists them)   [required]"},
    {.name = "set", .metavar = "KEY=VALUE", .kind = APP_OPT_CUSTOM, .parse = parse_set,
     .help = "set one of the kind's keys (docs/scenario.md); repeatable   [its defaults]"},
    {.name = "param", .metavar = "LABEL=VALUE", .kind = APP_OPT_CUSTOM, .parse = parse_param,
     .help = "a parameter dimension's value, >= 0; repeatable   [the prior's mean]"},
    {.name = "loads", .metavar = "L1,L2,...", .kind = APP_OPT_STRING, .offset = OPT(loads),
     .help = "the load of each step, in the kind's capacity unit, >= 0   [or --loads-file]"},
    {.name = "loads-file", .metavar = "FILE", .kind = APP_OPT_STRING, .offset = OPT(loads_file),
     .help = "the loads from a file, separated by commas, spaces or newlines   [or --loads]"},
    {.name = "fraction", .metavar = "F", .kind = APP_OPT_DOUBLE, .offset = OPT(fraction),
     .dmin = 0.0, .dmax = 1.0, .def = "1", .help = "the unit's share of its group's demand, %R"},
    {.name = "point", .kind = APP_OPT_FLAG, .offset = OPT(point),
     .help = "step with the kind's point_step (the rollouts') instead of its step"},
    {.name = "particles", .metavar = "N", .kind = APP_OPT_SIZE, .offset = OPT(particles),
     .umin = 1, .umax = 100000, .def = "1",
     .help = "identical particles the vectorised step runs over, %R"},
};

static const app_options_spec_t options_spec = {
    .prog = "reconf-kind",
    .synopsis = "--kind NAME [--set KEY=VALUE]... [--param LABEL=VALUE]...\n"
                "       (--loads L1,L2,... | --loads-file FILE) [options]",
    .description = "One running unit of a kind over a load profile, one mission step per load:\n"
                   "its state, capacity, failure and wear after each step, as CSV.",
    .epilogue = "docs/kinds.md (\"Tracing one unit\") describes the output.",
    .table = option_table,
    .count = sizeof option_table / sizeof option_table[0],
    .options_size = sizeof(options_t),
};

/* The loads of `text` (separated by commas or white space) into loads[]. */
static int parse_loads(const char *text, const char *flag, double *loads, size_t *count) {
  char why_buf[96];
  *count = 0;
  const char *p = text;
  for (;;) {
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') {
      p++;
    }
    if (*p == '\0') {
      break;
    }
    char token[64];
    size_t len = strcspn(p, ", \t\r\n");
    if (len == 0 || len >= sizeof token) {
      snprintf(why_buf, sizeof why_buf, "load %zu: %s", *count + 1,
               len == 0 ? "empty entry" : "too long");
      return app_options_bad(&options_spec, flag, len == 0 ? "" : "...", why_buf);
    }
    memcpy(token, p, len);
    token[len] = '\0';
    const char *why = NULL;
    if (*count >= MAX_LOADS) {
      return app_options_bad(&options_spec, flag, token, "more than 1000000 loads");
    }
    if (app_parse_double(token, 0.0, 1e12, &loads[*count], &why) != 0) {
      snprintf(why_buf, sizeof why_buf, "load %zu: %s (a finite number 0 .. 1e12)", *count + 1,
               why);
      return app_options_bad(&options_spec, flag, token, why_buf);
    }
    (*count)++;
    p += len;
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') {
      p++;
    }
    if (*p == ',') {
      p++;
      const char *q = p + strspn(p, " \t\r\n");
      if (*q == '\0' || *q == ',') {
        return app_options_bad(&options_spec, flag, text == p ? "" : "...",
                               "empty entry in the list of loads");
      }
    }
  }
  if (*count == 0) {
    return app_options_bad(&options_spec, flag, "", "no loads given");
  }
  return 0;
}

/* Each --set applied in order, then the scenario's checks on the unit. */
static int configure_unit(const rc_kind_t *kind, const options_t *o, rc_kind_block_t *block,
                          size_t steps, double max_load) {
  rc_kind_defaults(kind, block);
  rc_scenario_error_t err;
  for (size_t i = 0; i < o->sets; i++) {
    char key[64];
    const char *eq = strchr(o->set[i], '=');
    snprintf(key, sizeof key, "%.*s", (int)(eq - o->set[i]), o->set[i]);
    if (rc_scenario_set_kind_key(kind, block, key, eq + 1, &err) != RC_OK) {
      fprintf(stderr, "%s: --set %s: [%s] %s: %s\n", prog, o->set[i], err.section, err.key,
              err.message);
      return APP_EXIT_USAGE;
    }
  }
  if (rc_scenario_check_kind_unit(kind, block, steps, max_load, &err) != RC_OK) {
    fprintf(stderr, "%s: [%s] %s: %s\n", prog, err.section, err.key[0] ? err.key : "(unit)",
            err.message);
    return APP_EXIT_USAGE;
  }
  return 0;
}

/* theta: the priors' means, then each --param LABEL=VALUE. */
static int set_params(const rc_kind_t *kind, const options_t *o, const rc_kind_block_t *block,
                      double *theta) {
  for (size_t d = 0; d < kind->params; d++) {
    theta[d] = rc_kind_value(block, kind->param[d].mean_offset);
  }
  for (size_t i = 0; i < o->params; i++) {
    const char *eq = strchr(o->param[i], '=');
    const size_t len = (size_t)(eq - o->param[i]);
    size_t d = 0;
    while (d < kind->params &&
           (strlen(kind->param[d].label) != len || strncmp(kind->param[d].label, o->param[i], len))) {
      d++;
    }
    if (d == kind->params) {
      return app_options_bad(&options_spec, "param", o->param[i],
                             "no parameter dimension of that label in this kind");
    }
    const char *why = NULL;
    if (app_parse_double(eq + 1, 0.0, 1e300, &theta[d], &why) != 0) {
      return app_options_bad(&options_spec, "param", o->param[i], why);
    }
  }
  return 0;
}

/* The unit's rows and what one step needs. */
typedef struct {
  const rc_kind_t *kind;
  rc_kind_block_t block;
  size_t n;
  double *x[RC_KIND_MAX_STATES]; /* n particles per dimension */
  double *theta[RC_KIND_MAX_PARAMS];
  double *load, *fraction;
  void *work;
} trace_t;

static void trace_close(trace_t *t) {
  if (t->work != NULL) {
    t->kind->destroy(t->work);
  }
  for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
    free(t->x[d]);
  }
  for (size_t d = 0; d < RC_KIND_MAX_PARAMS; d++) {
    free(t->theta[d]);
  }
  free(t->load);
  free(t->fraction);
}

static int trace_open(trace_t *t, const double *theta) {
  const rc_kind_t *kind = t->kind;
  int ok = (t->load = calloc(t->n, sizeof(double))) != NULL &&
           (t->fraction = calloc(t->n, sizeof(double))) != NULL;
  for (size_t d = 0; ok && d < kind->states; d++) {
    ok = (t->x[d] = malloc(t->n * sizeof(double))) != NULL;
    for (size_t i = 0; ok && i < t->n; i++) {
      t->x[d][i] = rc_kind_value(&t->block, kind->state[d].initial_offset);
    }
  }
  for (size_t d = 0; ok && d < kind->params; d++) {
    ok = (t->theta[d] = malloc(t->n * sizeof(double))) != NULL;
    for (size_t i = 0; ok && i < t->n; i++) {
      t->theta[d][i] = theta[d];
    }
  }
  const rc_kind_block_t *blocks[1] = {&t->block};
  if (ok && kind->create != NULL) {
    ok = (t->work = kind->create(blocks, 1, t->n)) != NULL;
  }
  return ok;
}

/* One step of the unit; a failed unit carries nothing, as in the chain. */
static rc_status_t trace_step(trace_t *t, const options_t *o, const double *theta, double load,
                              double *carried) {
  const rc_kind_t *kind = t->kind;
  double x[RC_KIND_MAX_STATES];
  for (size_t d = 0; d < kind->states; d++) {
    x[d] = t->x[d][0];
  }
  const int down = kind->failed != NULL && kind->failed(&t->block, x);
  *carried = down ? 0.0 : load;
  const double fraction = down ? 0.0 : o->fraction;
  if (o->point) {
    kind->point_step(&t->block, x, theta, *carried, fraction, 1);
    for (size_t d = 0; d < kind->states; d++) {
      t->x[d][0] = x[d];
    }
    return RC_OK;
  }
  rc_kind_step_t s = {.count = t->n, .units = 1, .running = {1}};
  for (size_t i = 0; i < t->n; i++) {
    t->load[i] = *carried;
    t->fraction[i] = fraction;
  }
  for (size_t d = 0; d < kind->states; d++) {
    s.state[0][d] = t->x[d];
  }
  for (size_t d = 0; d < kind->params; d++) {
    s.param[0][d] = t->theta[d];
  }
  s.load[0] = t->load;
  s.fraction[0] = t->fraction;
  const rc_kind_block_t *blocks[1] = {&t->block};
  return kind->step(t->work, blocks, &s);
}

/* Every particle holds particle 0's state (bit for bit). */
static int particles_agree(const trace_t *t) {
  for (size_t d = 0; d < t->kind->states; d++) {
    for (size_t i = 1; i < t->n; i++) {
      if (memcmp(&t->x[d][i], &t->x[d][0], sizeof(double)) != 0) {
        return 0;
      }
    }
  }
  return 1;
}

static void print_header(const rc_kind_t *kind) {
  printf("step,load");
  for (size_t d = 0; d < kind->states; d++) {
    printf(",%s", kind->state[d].label);
  }
  printf(",capacity,failed,wear\n");
}

static void print_row(const trace_t *t, size_t step, const double *load) {
  const rc_kind_t *kind = t->kind;
  double x[RC_KIND_MAX_STATES];
  printf("%zu,", step);
  if (load != NULL) {
    printf("%.17g", *load);
  }
  for (size_t d = 0; d < kind->states; d++) {
    x[d] = t->x[d][0];
    printf(",%.17g", x[d]);
  }
  const int down = kind->failed != NULL && kind->failed(&t->block, x);
  printf(",%.17g,%d,%.17g\n", kind->capacity(&t->block, x), down,
         rc_kind_unit_wear(kind, &t->block, x));
}

static int run(trace_t *t, const options_t *o, const double *theta, const double *loads,
               size_t steps) {
  print_header(t->kind);
  print_row(t, 0, NULL);
  for (size_t k = 0; k < steps && !app_stdout_failed(); k++) {
    double carried = 0.0;
    rc_status_t st = trace_step(t, o, theta, loads[k], &carried);
    if (st != RC_OK) {
      fprintf(stderr, "%s: step %zu: the kind's step failed: %s\n", prog, k + 1,
              rc_strerror(st));
      return APP_EXIT_FAILURE;
    }
    if (!particles_agree(t)) {
      fprintf(stderr, "%s: step %zu: identical particles gave different states\n", prog, k + 1);
      return APP_EXIT_FAILURE;
    }
    print_row(t, k + 1, &carried);
  }
  return 0;
}

/* The loads of --loads or --loads-file (exactly one), into a new array. */
static int read_loads(const options_t *o, double **loads, size_t *steps) {
  if ((o->loads == NULL) == (o->loads_file == NULL)) {
    return app_options_fail(&options_spec, "give exactly one of --loads and --loads-file");
  }
  char *text = NULL;
  if (o->loads_file != NULL) {
    const char *why = NULL;
    text = app_read_file(o->loads_file, MAX_LOADS_FILE_BYTES, &why);
    if (text == NULL) {
      return app_options_bad(&options_spec, "loads-file", o->loads_file, why);
    }
  }
  const char *src = text != NULL ? text : o->loads;
  size_t cap = strlen(src) / 2 + 1;
  cap = cap > MAX_LOADS + 1 ? MAX_LOADS + 1 : cap;
  *loads = malloc(cap * sizeof(double));
  int rc = *loads == NULL ? APP_EXIT_FAILURE
                          : parse_loads(src, o->loads_file ? "loads-file" : "loads", *loads, steps);
  free(text);
  return rc;
}

int main(int argc, char **argv) {
  options_t o = {0};
  int rc = app_options_parse(&options_spec, &o, argc, argv, NULL);
  if (rc >= 0) {
    return app_stdout_status(prog, rc);
  }
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  const rc_kind_t *kind = o.kind ? rc_kinds_find(&kinds, o.kind) : NULL;
  if (kind == NULL) {
    return o.kind ? app_options_bad(&options_spec, "kind", o.kind, "no kind of that name")
                  : app_options_fail(&options_spec, "--kind NAME is required");
  }
  double *loads = NULL;
  size_t steps = 0;
  rc = read_loads(&o, &loads, &steps);
  double max_load = 0.0;
  for (size_t k = 0; rc == 0 && k < steps; k++) {
    max_load = loads[k] > max_load ? loads[k] : max_load;
  }
  trace_t t = {.kind = kind, .n = o.particles};
  double theta[RC_KIND_MAX_PARAMS] = {0};
  rc = rc != 0 ? rc : configure_unit(kind, &o, &t.block, steps, max_load);
  rc = rc != 0 ? rc : set_params(kind, &o, &t.block, theta);
  if (rc == 0 && !trace_open(&t, theta)) {
    fprintf(stderr, "%s: out of memory for %zu particles\n", prog, t.n);
    rc = APP_EXIT_FAILURE;
  }
  rc = rc != 0 ? rc : run(&t, &o, theta, loads, steps);
  trace_close(&t);
  free(loads);
  return app_stdout_status(prog, rc);
}
