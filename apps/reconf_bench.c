/* reconf-bench: how fast the planner decides on a scenario (the reference by
 * default, --scenario FILE for another system), for several particle
 * counts, against the paper's Julia timings (the reference only). */
#define _POSIX_C_SOURCE 200809L /* getrusage, strtok_r */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "app_common.h"
#include "bench_suite.h"
#include "app_options.h"
#include "reconf/kinds_builtin.h"
#include "reconf/reconf.h"

static const char *prog = "reconf-bench";

/* Paper, Table 6: first decision at 100 particles and 10,000 iterations. */
#define PAPER_FIRST_DECISION_S 1303.4
#define MAX_CASES 8
#define MAX_REPEATS 100

/* One way of running the planner, for the ablation. */
typedef struct {
  const char *name;
  int share_group_states;
  int skip_safe_groups;
  rc_integrator_kind_t rollout_integrator;
  size_t rollout_particles; /* 0: the library's default; SIZE_MAX: all */
  unsigned threads;         /* root-parallel searches; 0 or 1: one */
  int no_local_search;      /* answer with the tree search's best sequence as it is */
} variant_t;

static const variant_t default_variant = {"defaults", 1, 1, RC_INTEGRATOR_CVODE, 0, 1, 0};

typedef struct {
  app_shared_options_t shared; /* first: --scenario, --seed, --memory-mib */
  size_t particles[MAX_CASES];
  size_t cases;
  uint64_t iterations;
  unsigned repeats;
  unsigned warmup;
  size_t mission_particles; /* 0: no mission case */
  int json;
  int ablation;
  int integrators;
  int cost_model;
  unsigned threads; /* parallel cases with this many threads; 1 = none */
  bench_suite_options_t suite; /* --suite: plan quality instead of timing */
} options_t;

typedef struct {
  const char *kind; /* "first_step", "parallel" (first step, several threads) or "mission" */
  size_t particles;
  unsigned threads;
  double seconds[MAX_REPEATS]; /* first step: one decision; mission: all 16 */
  double median_s, min_s;
  double per_step_median_s; /* mission only */
  double per_step_min_s;    /* mission only */
  uint64_t iterations;      /* per repeat */
  uint64_t particle_steps;  /* per repeat */
  uint64_t group_steps;        /* per repeat: group-state steps computed */
  uint64_t reused_group_steps; /* per repeat: tree group steps that reused stored states */
  uint64_t steps_of_group[RC_MAX_GROUPS]; /* group_steps per group */
  size_t group_sets;           /* group-state pool entries in use */
  size_t stored_sets, nodes;
  size_t arena_used, arena_size;
  long peak_rss_bytes;
  double summed_risk; /* mission: applied; first step: the plan's predicted */
  double phase_s[5];  /* the last repeat's: first plan, exact, tree, descent, restarts */
  int exact;          /* the last repeat was solved exactly */
  uint64_t work;      /* the last repeat's particle group steps, restarts included */
  rc_planner_stats_t stats; /* the last repeat's planner stats (--cost-model's search line) */
} result_t;

/* "10,100,1000": 1..MAX_CASES particle counts. */
static int parse_list(const char *text, void *options, char *why, size_t why_size) {
  options_t *o = options;
  char buf[256];
  if (strlen(text) >= sizeof buf) {
    snprintf(why, why_size, "too long");
    return -1;
  }
  if (app_list_has_empty_entry(text)) {
    snprintf(why, why_size, "empty entry in the list (expected N,N,...)");
    return -1;
  }
  snprintf(buf, sizeof buf, "%s", text);
  o->cases = 0;
  for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    uint64_t n;
    const char *reason;
    if (o->cases == MAX_CASES) {
      snprintf(why, why_size, "too many counts (at most %d)", MAX_CASES);
      return -1;
    }
    if (app_parse_u64(tok, 1, RC_MAX_PARTICLES, &n, &reason) != 0) {
      snprintf(why, why_size, "'%s': %s, must be 1..%d", tok, reason, RC_MAX_PARTICLES);
      return -1;
    }
    o->particles[o->cases++] = (size_t)n;
  }
  if (o->cases == 0) {
    snprintf(why, why_size, "empty list");
    return -1;
  }
  return 0;
}

#define OPT(field) offsetof(options_t, field)

static const app_option_t option_table[] = {
    APP_OPTION_SCENARIO,
    {.name = "particles", .metavar = "LIST", .kind = APP_OPT_CUSTOM, .parse = parse_list,
     .def = "10,100,1000", .help = "comma-separated particle counts (at most 8)"},
    {.name = "iterations", .metavar = "N", .kind = APP_OPT_U64, .offset = OPT(iterations),
     .umin = 1, .umax = UINT32_MAX, .def = "10000", .help = "iterations per decision"},
    {.name = "repeats", .metavar = "R", .kind = APP_OPT_UNSIGNED, .offset = OPT(repeats),
     .umin = 1, .umax = MAX_REPEATS, .def = "5", .help = "timed repeats per case, %R"},
    {.name = "warmup", .metavar = "W", .kind = APP_OPT_UNSIGNED, .offset = OPT(warmup), .umin = 0,
     .umax = 100, .def = "1", .help = "untimed decisions before them, %R"},
    {.name = "mission-particles", .metavar = "N", .kind = APP_OPT_SIZE,
     .offset = OPT(mission_particles), .umin = 0, .umax = RC_MAX_PARTICLES, .def = "100",
     .help = "particles of the mission case, 0 = none"},
    APP_OPTION_MEMORY_MIB,
    APP_OPTION_SEED,
    {.name = "threads", .metavar = "T", .kind = APP_OPT_UNSIGNED, .offset = OPT(threads),
     .umin = 1, .umax = RC_MAX_THREADS, .def = "2",
     .help = "also time each first decision with T root-parallel\n"
             "searches (the same total iterations), 1 = not"},
    {.name = "json", .kind = APP_OPT_FLAG, .offset = OPT(json),
     .help = "print one JSON array instead of the table"},
    {.name = "ablation", .kind = APP_OPT_FLAG, .offset = OPT(ablation),
     .help = "instead: the first decision at the first particle count with\n"
             "each speed-up switched off in turn, as ratios in one run"},
    {.name = "integrators", .kind = APP_OPT_FLAG, .offset = OPT(integrators),
     .help = "instead: leak-ODE integrators against a tight CVODE reference\n"
             "over whole missions (error and time per transition)"},
    {.name = "cost-model", .kind = APP_OPT_FLAG, .offset = OPT(cost_model),
     .help = "instead: the first decision at the first particle count against its\n"
             "floor: phases, work, and each group's step in a tight loop"},
    APP_OPT_HEADING("plan quality (docs/suite.md)"),
    {.name = "suite", .metavar = "DIR", .kind = APP_OPT_STRING, .offset = OPT(suite.dir),
     .help = "instead: the regret of each method on the suite in DIR (scenarios/suite):\n"
             "the first decision of every problem at --suite-particles, judged\n"
             "against DIR/references.csv   [none]"},
    {.name = "suite-particles", .metavar = "N", .kind = APP_OPT_SIZE,
     .offset = OPT(suite.particles), .umin = 1, .umax = 10000, .def = "100",
     .help = "root particles of the suite's problems, %R"},
    {.name = "methods", .metavar = "LIST", .kind = APP_OPT_STRING, .offset = OPT(suite.methods),
     .help = "of standard, greedy, vanilla, previous, defaults, norestarts, kicks,\n"
             "nofloor, share10, share25, share50, share100, rk4, risk, success, time,\n"
             "lex, steps\n"
             "(docs/suite.md)   "
             "[standard,greedy,vanilla,previous,defaults]"},
    {.name = "budgets", .metavar = "LIST", .kind = APP_OPT_STRING, .offset = OPT(suite.budgets),
     .def = "10k,100ms,1s", .help = "per decision: N or Nk iterations, Nms or Ns of wall clock"},
    {.name = "split", .metavar = "NAME", .kind = APP_OPT_STRING, .offset = OPT(suite.split),
     .def = "all", .help = "all, tune or held_out"},
    {.name = "problems", .metavar = "LIST", .kind = APP_OPT_STRING, .offset = OPT(suite.problem),
     .help = "only the problems whose name contains one of the comma-separated\n"
             "parts of LIST (p01,p07 or three_gensets)   [all]"},
    {.name = "check-method", .metavar = "NAME", .kind = APP_OPT_STRING,
     .offset = OPT(suite.check_method), .def = "defaults",
     .help = "the method --check-mean and --check-worst apply to"},
    {.name = "check-mean", .metavar = "X", .kind = APP_OPT_DOUBLE, .offset = OPT(suite.check_mean),
     .dmin = 0, .dmax = 64, .def = "0",
     .help = "exit 1 when its mean regret under a budget exceeds X, 0 = no check"},
    {.name = "check-worst", .metavar = "X", .kind = APP_OPT_DOUBLE,
     .offset = OPT(suite.check_worst), .dmin = 0, .dmax = 64, .def = "0",
     .help = "the same for the worst regret"},
    {.name = "plans-out", .metavar = "FILE", .kind = APP_OPT_STRING,
     .offset = OPT(suite.plans_out),
     .help = "also write every plan to FILE (the references.csv format, for\n"
             "reconf-reference --previous)   [none]"},
};

static const app_options_spec_t options_spec = {
    .prog = "reconf-bench",
    .synopsis = "[options]",
    .description =
        "Times the MCTSUP planner on a scenario (the reference unless --scenario): the first\n"
        "decision for each particle count, and the whole mission (--monitor none).\n"
        "The paper's timing (x_paper) applies to the reference scenario only.",
    .epilogue = "A figure that does not apply to a case is printed as '-'.",
    .table = option_table,
    .count = sizeof option_table / sizeof option_table[0],
    .options_size = sizeof(options_t),
};

static int parse_args(int argc, char **argv, options_t *o) {
  memset(o, 0, sizeof *o);
  return app_options_parse(&options_spec, o, argc, argv, NULL);
}

static int compare_doubles(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static void summarise(result_t *r, unsigned repeats) {
  double sorted[MAX_REPEATS];
  memcpy(sorted, r->seconds, repeats * sizeof(double));
  qsort(sorted, repeats, sizeof(double), compare_doubles);
  r->min_s = sorted[0];
  r->median_s = repeats % 2 ? sorted[repeats / 2]
                            : 0.5 * (sorted[repeats / 2 - 1] + sorted[repeats / 2]);
}

static long peak_rss_bytes(void) {
  struct rusage ru;
  return getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_maxrss * 1024L : -1L;
}

/* What the output says about the scenario. */
typedef struct {
  const char *label;    /* "reference scenario" or "scenario FILE" */
  const char *path;     /* NULL for the built-in one */
  int is_reference;     /* the paper's timing applies */
  char system[RC_CONFIGURATION_NAME_MAX]; /* every unit: "E1+E2/M1+M2" */
} scenario_info_t;

static void describe(const options_t *o, const rc_scenario_t *s, scenario_info_t *info) {
  static char label[512];
  const rc_system_t *sys = &s->system;
  info->path = o->shared.scenario_path;
  info->is_reference = app_scenario_is_reference(s);
  if (info->path == NULL) {
    snprintf(label, sizeof label, "reference scenario");
  } else {
    snprintf(label, sizeof label, "scenario %s%s", info->path,
             info->is_reference ? " (the reference)" : "");
  }
  info->label = label;
  size_t used = 0;
  info->system[0] = '\0';
  for (size_t g = 0; g < sys->groups; g++) {
    for (size_t k = 0; k < sys->group[g].units; k++) {
      const char *sep = k ? "+" : (g ? "/" : "");
      used += (size_t)snprintf(info->system + used, sizeof info->system - used, "%s%s", sep,
                               sys->unit[sys->group[g].first_unit + k].name);
      used = used < sizeof info->system ? used : sizeof info->system - 1;
    }
  }
}

/* Everything one case needs, for n particles. */
typedef struct {
  rc_powerchain_t *tree;
  void *root_mem, *estimate_mem;
  rc_particles_t root, estimate;
  app_planner_t ap;
} bench_t;

static void bench_close(bench_t *b) {
  app_planner_close(&b->ap);
  rc_powerchain_destroy(b->tree);
  free(b->root_mem);
  free(b->estimate_mem);
}

static int bench_open(bench_t *b, const options_t *o, const rc_scenario_t *s, size_t n,
                      const variant_t *v) {
  memset(b, 0, sizeof *b);
  const rc_system_t *sys = &s->system;
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, n);
  cfg.iterations = o->iterations;
  cfg.share_group_states = v->share_group_states;
  cfg.skip_safe_groups = v->skip_safe_groups;
  cfg.improve = v->no_local_search ? RC_IMPROVE_NONE : cfg.improve;
  cfg.greedy_seed = v->no_local_search ? 0 : cfg.greedy_seed;
  if (v->rollout_particles > 0) {
    cfg.rollout_particles = v->rollout_particles < n ? v->rollout_particles : n;
  }
  const size_t bytes = rc_particles_bytes(sys, n);
  b->tree = rc_powerchain_create(sys, n);
  b->root_mem = malloc(bytes);
  b->estimate_mem = malloc(bytes);
  if (!b->tree || !b->root_mem || !b->estimate_mem) {
    fprintf(stderr, "%s: cannot reserve memory for %zu particles\n", prog, n);
    return APP_EXIT_FAILURE;
  }
  rc_rng_t rng;
  rc_rng_seed(&rng, o->shared.seed);
  rc_status_t st = rc_particles_init(&b->root, sys, n, b->root_mem, bytes);
  st = st ? st : rc_particles_init(&b->estimate, sys, n, b->estimate_mem, bytes);
  st = st ? st : rc_particles_sample_prior(&b->root, n, sys, &rng);
  if (st != RC_OK) {
    fprintf(stderr, "%s: sampling %zu particles: %s\n", prog, n, rc_strerror(st));
    return APP_EXIT_FAILURE;
  }
  return app_planner_open(&b->ap, prog, s, &cfg, v->rollout_integrator, 4,
                          o->shared.memory_mib, v->threads > 1 ? v->threads : 1);
}

/* One decision at the first step; the same seed every time, so the same work. */
static rc_status_t first_decision(bench_t *b, const options_t *o, const rc_scenario_t *s,
                                  const rc_mission_t *m) {
  rc_rng_t rng;
  rc_rng_seed(&rng, o->shared.seed);
  return app_planner_plan(&b->ap, &b->root, m, 0, rc_system_standard(&s->system), &rng);
}

/* The whole mission: plan, apply, propagate (no monitor). A step that allows
 * no configuration changes nothing and counts risk 1. */
static rc_status_t whole_mission(bench_t *b, const options_t *o, const rc_scenario_t *s,
                                 const rc_mission_t *m, double *seconds, double *step_s,
                                 double *summed_risk, uint64_t *iterations,
                                 uint64_t *particle_steps) {
  const rc_system_t *sys = &s->system;
  rc_rng_t rng;
  rc_rng_seed(&rng, o->shared.seed);
  rc_particles_copy(&b->estimate, &b->root);
  int previous = rc_system_standard(sys);
  *seconds = *summed_risk = 0.0;
  *iterations = *particle_steps = 0;
  for (size_t t = 0; t < m->steps; t++) {
    rc_status_t st = app_planner_plan(&b->ap, &b->estimate, m, t, previous, &rng);
    const int c = b->ap.plan->chosen;
    if (st == RC_OK && c >= 0) {
      st = rc_powerchain_transition(b->tree, &b->estimate, &b->estimate, (size_t)c,
                                    &m->demand[t]);
    }
    if (st != RC_OK) {
      return st;
    }
    previous = c;
    step_s[t] = b->ap.plan->stats.seconds;
    *seconds += step_s[t];
    *iterations += b->ap.plan->stats.iterations;
    *particle_steps += b->ap.plan->stats.particle_steps;
    *summed_risk +=
        c < 0 ? 1.0 : rc_powerchain_risk(sys, &b->estimate, (size_t)c, &m->demand[t]);
  }
  return RC_OK;
}

static void fill_stats(result_t *r, const char *kind, size_t n, const rc_plan_t *plan) {
  r->kind = kind;
  r->group_steps = plan->stats.group_steps;
  r->reused_group_steps = plan->stats.reused_group_steps;
  const rc_planner_stats_t *ps = &plan->stats;
  const double phases[5] = {ps->first_plan_seconds, ps->exact_seconds, ps->tree_seconds,
                            ps->descent_seconds, ps->restart_seconds};
  memcpy(r->phase_s, phases, sizeof phases);
  r->exact = ps->exact;
  r->work = ps->work_before_kicks + ps->kick_work;
  r->stats = *ps;
  memcpy(r->steps_of_group, plan->stats.steps_of_group, sizeof r->steps_of_group);
  r->group_sets = plan->stats.group_sets;
  r->stored_sets = plan->stats.stored_sets;
  r->nodes = plan->stats.nodes;
  r->particles = n;
  r->arena_used = plan->stats.arena_bytes;
  r->arena_size = plan->stats.arena_size;
}

static int run_first_step(const options_t *o, const rc_scenario_t *s, const rc_mission_t *m,
                          size_t n, const variant_t *v, result_t *r) {
  bench_t b;
  int rc = bench_open(&b, o, s, n, v);
  rc_status_t st = RC_OK;
  for (unsigned k = 0; rc == 0 && st == RC_OK && k < o->warmup + o->repeats; k++) {
    st = first_decision(&b, o, s, m);
    if (st == RC_OK && k >= o->warmup) {
      r->seconds[k - o->warmup] = b.ap.plan->stats.seconds;
    }
  }
  if (rc == 0 && st != RC_OK) {
    fprintf(stderr, "%s: planning failed: %s\n", prog, rc_strerror(st));
    rc = APP_EXIT_FAILURE;
  }
  if (rc == 0) {
    fill_stats(r, v->threads > 1 ? "parallel" : "first_step", n, b.ap.plan);
    r->threads = v->threads > 1 ? v->threads : 1;
    r->iterations = b.ap.plan->stats.iterations;
    r->particle_steps = b.ap.plan->stats.particle_steps;
    r->summed_risk = b.ap.plan->predicted_summed_risk;
    summarise(r, o->repeats);
  }
  bench_close(&b);
  r->peak_rss_bytes = peak_rss_bytes();
  return rc;
}

static int run_mission(const options_t *o, const rc_scenario_t *s, const rc_mission_t *m,
                       result_t *r) {
  bench_t b;
  const size_t n = o->mission_particles;
  int rc = bench_open(&b, o, s, n, &default_variant);
  double step_s[RC_MAX_STEPS];
  static double all_steps[MAX_REPEATS * RC_MAX_STEPS];
  size_t steps_seen = 0;
  for (unsigned k = 0; rc == 0 && k < o->warmup + o->repeats; k++) {
    double seconds;
    rc_status_t st = whole_mission(&b, o, s, m, &seconds, step_s, &r->summed_risk,
                                   &r->iterations, &r->particle_steps);
    if (st != RC_OK) {
      fprintf(stderr, "%s: mission failed: %s\n", prog, rc_strerror(st));
      rc = APP_EXIT_FAILURE;
    } else if (k >= o->warmup) {
      r->seconds[k - o->warmup] = seconds;
      memcpy(all_steps + steps_seen, step_s, m->steps * sizeof(double));
      steps_seen += m->steps;
    }
  }
  if (rc == 0) {
    fill_stats(r, "mission", n, b.ap.plan);
    r->threads = 1;
    summarise(r, o->repeats);
    qsort(all_steps, steps_seen, sizeof(double), compare_doubles);
    r->per_step_median_s = all_steps[steps_seen / 2];
    r->per_step_min_s = all_steps[0];
  }
  bench_close(&b);
  r->peak_rss_bytes = peak_rss_bytes();
  return rc;
}

/* The one-thread first decision at `particles`, or NULL. */
static const result_t *first_step_case(size_t particles, const result_t *all, size_t count) {
  for (size_t i = 0; i < count; i++) {
    if (strcmp(all[i].kind, "first_step") == 0 && all[i].particles == particles) {
      return &all[i];
    }
  }
  return NULL;
}

/* Decision time relative to the one-thread first decision at 100 particles;
 * 0 when there is none. */
static double ratio_to_100(const result_t *r, const result_t *all, size_t count) {
  const result_t *base = first_step_case(100, all, count);
  return base ? r->median_s / base->median_s : 0.0;
}

/* A ratio or "-" where it does not apply, right-aligned in `width`. */
static void print_figure(int applies, const char *format, double value, int width) {
  char text[64];
  if (applies) {
    snprintf(text, sizeof text, format, value);
  } else {
    snprintf(text, sizeof text, "-");
  }
  printf(" %*s", width, text);
}

static void print_table(const options_t *o, const scenario_info_t *info, const rc_scenario_t *s,
                        const result_t *r, size_t count) {
  printf("reconf-bench: %s, system %s (%zu configurations), %llu iterations, %u repeats after "
         "%u warm-up\n",
         info->label, info->system, s->system.configurations, (unsigned long long)o->iterations,
         o->repeats, o->warmup);
  printf("%-10s %9s %10s %10s %10s %13s %11s %11s %10s\n", "case", "particles", "median_s",
         "min_s", "x_paper", "iterations/s", "arena_MiB", "rss_MiB", "vs_100p");
  for (size_t i = 0; i < count; i++) {
    const int first = strcmp(r[i].kind, "mission") != 0;
    const double per_s = (double)r[i].iterations / r[i].median_s;
    printf("%-10s %9zu %10.4f %10.4f", r[i].kind, r[i].particles, r[i].median_s, r[i].min_s);
    print_figure(first && info->is_reference, "%.0f", PAPER_FIRST_DECISION_S / r[i].median_s,
                 10);
    printf(" %13.0f %11.2f %11.1f", per_s, (double)r[i].arena_used / (1 << 20),
           (double)r[i].peak_rss_bytes / (1 << 20));
    const double vs = ratio_to_100(&r[i], r, count);
    print_figure(first && vs > 0.0, "%.2f", vs, 10);
    printf("\n");
    printf("%-10s %s: %zu nodes, %zu with stored states, %llu group steps (", "",
           first ? "decision" : "last decision", r[i].nodes, r[i].stored_sets,
           (unsigned long long)r[i].group_steps);
    for (size_t g = 0; g < s->system.groups; g++) {
      printf("%s%s %llu", g ? ", " : "", s->system.group[g].name,
             (unsigned long long)r[i].steps_of_group[g]);
    }
    printf("), %llu reused, %zu group sets\n", (unsigned long long)r[i].reused_group_steps,
           r[i].group_sets);
    printf("%-10s phases (s): first plan %.4f, exact %.4f%s, tree %.4f, descent %.4f, "
           "restarts %.4f\n",
           "", r[i].phase_s[0], r[i].phase_s[1], r[i].exact ? " (solved)" : "", r[i].phase_s[2],
           r[i].phase_s[3], r[i].phase_s[4]);
    const result_t *single = first_step_case(r[i].particles, r, count);
    if (strcmp(r[i].kind, "parallel") == 0 && single != NULL) {
      printf("%-10s %u threads: %.2fx faster than one, plan risk %.4f (one thread: %.4f)\n",
             "", r[i].threads, single->median_s / r[i].median_s, r[i].summed_risk,
             single->summed_risk);
    } else if (strcmp(r[i].kind, "mission") == 0) {
      printf("%-10s summed risk %.4f, median decision %.4f s\n", "", r[i].summed_risk,
             r[i].per_step_median_s);
    }
  }
  if (info->is_reference) {
    printf("x_paper: the paper's first decision (%.1f s, 100 particles, Julia) over ours.\n",
           PAPER_FIRST_DECISION_S);
  } else {
    printf("x_paper: '-', the paper timed the reference scenario only.\n");
  }
}

/* `text` as a JSON string. */
static void json_string(const char *text) {
  putchar('"');
  for (const unsigned char *p = (const unsigned char *)text; *p; p++) {
    if (*p == '"' || *p == '\\') {
      printf("\\%c", *p);
    } else if (*p < 0x20) {
      printf("\\u%04x", *p);
    } else {
      putchar(*p);
    }
  }
  putchar('"');
}

/* ", "key": value", or null where the figure does not apply. */
static void json_figure(const char *key, int applies, double value) {
  if (applies) {
    printf(", \"%s\": %.6g", key, value);
  } else {
    printf(", \"%s\": null", key);
  }
}

static void print_json(const options_t *o, const scenario_info_t *info, const rc_scenario_t *s,
                       const result_t *r, size_t count) {
  printf("[\n");
  for (size_t i = 0; i < count; i++) {
    const int first = strcmp(r[i].kind, "mission") != 0;
    printf("  {\"case\": \"%s\", \"particles\": %zu, \"threads\": %u, \"iterations\": %llu, "
           "\"repeats\": %u, \"scenario\": ",
           r[i].kind, r[i].particles, r[i].threads, (unsigned long long)o->iterations,
           o->repeats);
    json_string(info->path ? info->path : "reference");
    printf(", \"system\": ");
    json_string(info->system);
    printf(", \"configurations\": %zu", s->system.configurations);
    printf(", \"decision_s_median\": %.6g, \"decision_s_min\": %.6g, "
           "\"iterations_per_s\": %.6g, \"particle_steps_per_s\": %.6g, "
           "\"arena_bytes\": %zu, \"arena_size_bytes\": %zu, \"peak_rss_bytes\": %ld",
           first ? r[i].median_s : r[i].per_step_median_s, first ? r[i].min_s : r[i].per_step_min_s,
           (double)r[i].iterations / r[i].median_s, (double)r[i].particle_steps / r[i].median_s,
           r[i].arena_used, r[i].arena_size, r[i].peak_rss_bytes);
    printf(", \"nodes\": %zu, \"stored_sets\": %zu, \"group_steps\": %llu, "
           "\"reused_group_steps\": %llu, \"group_sets\": %zu",
           r[i].nodes, r[i].stored_sets, (unsigned long long)r[i].group_steps,
           (unsigned long long)r[i].reused_group_steps, r[i].group_sets);
    printf(", \"group_steps_by_group\": {");
    for (size_t g = 0; g < s->system.groups; g++) {
      printf("%s\"%s\": %llu", g ? ", " : "", s->system.group[g].name,
             (unsigned long long)r[i].steps_of_group[g]);
    }
    printf("}");
    if (first) { /* null where a figure does not apply, as '-' in the table */
      json_figure("paper_s", info->is_reference, PAPER_FIRST_DECISION_S);
      json_figure("speedup_vs_paper", info->is_reference, PAPER_FIRST_DECISION_S / r[i].median_s);
      const double vs = ratio_to_100(&r[i], r, count);
      json_figure("time_vs_100_particles", vs > 0.0, vs);
      printf(", \"plan_summed_risk\": %.6g", r[i].summed_risk);
      const result_t *single = first_step_case(r[i].particles, r, count);
      const int parallel = strcmp(r[i].kind, "parallel") == 0 && single != NULL;
      json_figure("speedup_vs_1_thread", parallel,
                  parallel ? single->median_s / r[i].median_s : 0.0);
    } else {
      printf(", \"mission_s_median\": %.6g, \"mission_s_min\": %.6g, \"summed_risk\": %.6g",
             r[i].median_s, r[i].min_s, r[i].summed_risk);
    }
    printf("}%s\n", i + 1 < count ? "," : "");
  }
  printf("]\n");
}

/* The configuration of step t in mission pattern `k`: pattern 0 is the
 * fallback (the standard configuration when allowed); the others cycle
 * through the step's allowed configurations from different offsets, so
 * single-generator high-demand steps (the hardest for the integrators: the
 * load saturates mid-step) are included. -1 when the step allows none. */
static int pattern_config(const rc_system_t *sys, int k, size_t t) {
  if (k == 0) {
    return rc_system_fallback(sys, t);
  }
  static uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t count = rc_system_allowed_list(sys, t, allowed);
  return count ? (int)allowed[(t * 7 + (size_t)k) % count] : -1;
}

typedef struct {
  const char *name;
  rc_integrator_kind_t kind;
  unsigned substeps;
  /* The leak ODE's integrator and its tolerances (0: the scenario's). */
  rc_leak_integrator_t leak;
  double rel_tol, abs_tol_m2;
} integrator_case_t;

/* `sys` with every boost_leak unit's leak integrator and, where given,
 * tolerances set as the case says. */
static void set_leak_integrator(rc_system_t *sys, const integrator_case_t *c) {
  for (size_t u = 0; u < sys->units; u++) {
    if (rc_system_unit_kind(sys, u) == &rc_kind_boost_leak) {
      rc_boost_leak_t b = rc_boost_leak_get(&sys->unit[u].model);
      b.engine.integrator = c->leak;
      b.engine.rel_tol = c->rel_tol > 0.0 ? c->rel_tol : b.engine.rel_tol;
      b.engine.abs_tol_m2 = c->abs_tol_m2 > 0.0 ? c->abs_tol_m2 : b.engine.abs_tol_m2;
      rc_boost_leak_set(&sys->unit[u].model, &b);
    }
  }
}

/* The largest error over every boost_leak unit's leak areas of `b` against
 * the reference `a`, absolute and as a share of that unit's A_L,max. */
static void leak_errors(const rc_system_t *sys, const rc_particles_t *a, const rc_particles_t *b,
                        double *worst, double *worst_relative) {
  for (size_t u = 0; u < sys->units; u++) {
    if (rc_system_unit_kind(sys, u) != &rc_kind_boost_leak) {
      continue;
    }
    const size_t d = sys->unit[u].state_dim;
    const double cap = rc_boost_leak_get(&sys->unit[u].model).engine.max_leak_area_m2;
    for (size_t i = 0; i < a->count; i++) {
      const double e = fabs(b->state[d][i] - a->state[d][i]);
      *worst = e > *worst ? e : *worst;
      *worst_relative = e / cap > *worst_relative ? e / cap : *worst_relative;
    }
  }
}

/* Case c's whole missions of every pattern, free running (errors compound
 * as in a rollout) against the reference `ref`: its worst leak errors. */
static rc_status_t integrator_error(rc_powerchain_t *ref, rc_powerchain_t *pc,
                                    const rc_particles_t *root, rc_particles_t *a,
                                    rc_particles_t *b, const rc_mission_t *m, double *worst,
                                    double *worst_relative) {
  const rc_system_t *sys = rc_powerchain_system(ref);
  *worst = *worst_relative = 0.0;
  for (int k = 0; k < 10; k++) {
    rc_particles_copy(a, root);
    rc_particles_copy(b, root);
    for (size_t t = 0; t < m->steps; t++) {
      const int cfg = pattern_config(sys, k, t);
      if (cfg < 0) {
        continue;
      }
      rc_status_t st = rc_powerchain_transition(ref, a, a, (size_t)cfg, &m->demand[t]);
      st = st ? st : rc_powerchain_transition(pc, b, b, (size_t)cfg, &m->demand[t]);
      if (st != RC_OK) {
        return st;
      }
      leak_errors(sys, a, b, worst, worst_relative);
    }
  }
  return RC_OK;
}

/* The generator groups' transitions alone (rc_powerchain_step_group, the
 * leak ODE of every running unit over the whole set), from the reference's
 * states along the same missions: at each group transition every case
 * steps a copy `scratch` of it in turn, `rounds` times, the first case
 * rotating round by round. seconds[(c * capacity + i) * rounds + r]: case
 * c's time at group transition i in round r; *group_steps of them
 * (at most `capacity`). */
static rc_status_t integrator_times(rc_powerchain_t *ref, rc_powerchain_t *const *pc,
                                    size_t cases, const rc_particles_t *root, rc_particles_t *a,
                                    rc_particles_t *scratch, const rc_mission_t *m,
                                    unsigned rounds, size_t capacity, double *seconds,
                                    size_t *group_steps) {
  const rc_system_t *sys = rc_powerchain_system(ref);
  *group_steps = 0;
  for (int k = 0; k < 10; k++) {
    rc_particles_copy(a, root);
    for (size_t t = 0; t < m->steps; t++) {
      const int cfg = pattern_config(sys, k, t);
      if (cfg < 0) {
        continue;
      }
      for (size_t g = 0; g < sys->groups && *group_steps < capacity; g++) {
        const unsigned subset = sys->configuration[cfg].subset[g];
        if (sys->group[g].kind != &rc_kind_boost_leak || subset == 0) {
          continue;
        }
        const size_t i = (*group_steps)++;
        for (unsigned r = 0; r < rounds; r++) {
          for (size_t q = 0; q < cases; q++) {
            const size_t c = (q + r) % cases;
            rc_particles_copy(scratch, a);
            const double t0 = app_monotonic_s();
            const rc_status_t st = rc_powerchain_step_group(pc[c], scratch, g, subset,
                                                            &m->demand[t]);
            seconds[(c * capacity + i) * rounds + r] = app_monotonic_s() - t0;
            if (st != RC_OK) {
              return st;
            }
          }
        }
      }
      const rc_status_t st = rc_powerchain_transition(ref, a, a, (size_t)cfg, &m->demand[t]);
      if (st != RC_OK) {
        return st;
      }
    }
  }
  return RC_OK;
}

static double median_of(double *x, size_t n) {
  qsort(x, n, sizeof *x, compare_doubles);
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/* Case c's time summed over the group transitions, each transition's the
 * median of its rounds: a time slice lost to another process lands in one
 * round of one transition and moves no median. */
static double summed_medians(double *seconds, size_t c, size_t capacity, size_t group_steps,
                             unsigned rounds) {
  double sum = 0.0;
  for (size_t i = 0; i < group_steps; i++) {
    sum += median_of(seconds + (c * capacity + i) * rounds, rounds);
  }
  return sum;
}

/* One row per case: its worst leak error over whole missions against CVODE
 * at rel 1e-10 / abs 1e-14, its time per generator-group transition (each
 * transition's median over the rounds, averaged) and that time over the
 * first case's (CVODE at the defaults). */
static int run_integrators(const options_t *o, const rc_scenario_t *s, const rc_mission_t *m) {
  static const integrator_case_t cases[] = {
      {"CVODE (defaults)", RC_INTEGRATOR_CVODE, 1, RC_LEAK_INTEGRATOR_CVODE, 0, 0},
      {"DP54 (defaults)", RC_INTEGRATOR_CVODE, 1, RC_LEAK_INTEGRATOR_DP54, 0, 0},
      {"DP54, rel 1e-5 abs 1e-9", RC_INTEGRATOR_CVODE, 1, RC_LEAK_INTEGRATOR_DP54, 1e-5, 1e-9},
      {"DP54, rel 1e-8 abs 1e-12", RC_INTEGRATOR_CVODE, 1, RC_LEAK_INTEGRATOR_DP54, 1e-8, 1e-12},
      {"RK4, 2 steps", RC_INTEGRATOR_RK4, 2, RC_LEAK_INTEGRATOR_CVODE, 0, 0},
      {"RK4, 4 steps", RC_INTEGRATOR_RK4, 4, RC_LEAK_INTEGRATOR_CVODE, 0, 0},
      {"RK4, 8 steps", RC_INTEGRATOR_RK4, 8, RC_LEAK_INTEGRATOR_CVODE, 0, 0},
      {"RK4, 16 steps", RC_INTEGRATOR_RK4, 16, RC_LEAK_INTEGRATOR_CVODE, 0, 0},
  };
  enum { CASES = sizeof cases / sizeof cases[0] };
  const rc_system_t *sys = &s->system;
  size_t leaks = 0;
  for (size_t u = 0; u < sys->units; u++) {
    leaks += rc_system_unit_kind(sys, u) == &rc_kind_boost_leak;
  }
  if (leaks == 0) {
    printf("reconf-bench --integrators: the system has no boost_leak unit, no leak ODE\n");
    return 0;
  }
  const size_t n = o->particles[0];
  const unsigned rounds = o->repeats;
  static rc_system_t tight, variant[CASES];
  static const integrator_case_t reference = {"reference", RC_INTEGRATOR_CVODE, 1,
                                               RC_LEAK_INTEGRATOR_CVODE, 1e-10, 1e-14};
  tight = *sys;
  set_leak_integrator(&tight, &reference); /* CVODE whichever the default is */
  const size_t bytes = rc_particles_bytes(sys, n);
  rc_powerchain_t *ref = rc_powerchain_create(&tight, n);
  rc_powerchain_t *pc[CASES] = {0};
  void *mem[3] = {malloc(bytes), malloc(bytes), malloc(bytes)};
  const size_t capacity = 10 * m->steps * sys->groups;
  double *seconds = malloc(CASES * capacity * rounds * sizeof *seconds);
  int rc = ref && mem[0] && mem[1] && mem[2] && seconds ? 0 : APP_EXIT_FAILURE;
  for (size_t c = 0; rc == 0 && c < CASES; c++) {
    variant[c] = *sys;
    set_leak_integrator(&variant[c], &cases[c]);
    pc[c] = rc_powerchain_create(&variant[c], n);
    rc = pc[c] ? 0 : APP_EXIT_FAILURE;
    if (rc == 0) {
      rc_powerchain_set_integrator(pc[c], cases[c].kind, cases[c].substeps);
    }
  }
  if (rc != 0) {
    fprintf(stderr, "%s: cannot reserve memory for %zu particles\n", prog, n);
  }
  rc_particles_t root, a, b;
  rc_rng_t rng;
  rc_rng_seed(&rng, o->shared.seed);
  if (rc == 0 && (rc_particles_init(&root, sys, n, mem[0], bytes) != RC_OK ||
                  rc_particles_init(&a, sys, n, mem[1], bytes) != RC_OK ||
                  rc_particles_init(&b, sys, n, mem[2], bytes) != RC_OK ||
                  rc_particles_sample_prior(&root, n, sys, &rng) != RC_OK)) {
    fprintf(stderr, "%s: cannot sample %zu particles\n", prog, n);
    rc = APP_EXIT_FAILURE;
  }
  size_t group_steps = 0;
  rc_status_t st = RC_OK;
  if (rc == 0) {
    st = integrator_times(ref, pc, CASES, &root, &a, &b, m, rounds, capacity, seconds,
                          &group_steps);
  }
  if (rc == 0 && st == RC_OK) {
    printf("reconf-bench --integrators: %zu particles, 10 missions of %zu steps (the fallback "
           "and 9 cycles through the allowed configurations), %zu leak areas; %zu generator-"
           "group transitions timed alone, the cases in turn, each the median of %u rounds\n",
           n, m->steps, leaks, group_steps, rounds);
    printf("%-32s %18s %10s %16s %10s\n", "integrator", "max_leak_error_m2", "of_A_max",
           "us/group_step", "x_CVODE");
  }
  const double cvode_total =
      rc == 0 && st == RC_OK ? summed_medians(seconds, 0, capacity, group_steps, rounds) : 1.0;
  for (size_t c = 0; rc == 0 && st == RC_OK && c < CASES; c++) {
    double worst, worst_relative;
    st = integrator_error(ref, pc[c], &root, &a, &b, m, &worst, &worst_relative);
    const double total = summed_medians(seconds, c, capacity, group_steps, rounds);
    if (st == RC_OK) {
      printf("%-32s %18.3e %10.2e %16.2f %10.3f\n", cases[c].name, worst, worst_relative,
             1e6 * total / (double)(group_steps ? group_steps : 1), total / cvode_total);
    }
  }
  if (st != RC_OK) {
    fprintf(stderr, "%s: an integrator failed: %s\n", prog, rc_strerror(st));
    rc = APP_EXIT_FAILURE;
  }
  for (size_t c = 0; c < CASES; c++) {
    rc_powerchain_destroy(pc[c]);
  }
  rc_powerchain_destroy(ref);
  free(mem[0]);
  free(mem[1]);
  free(mem[2]);
  free(seconds);
  return rc;
}

/* Each speed-up off in turn, same particles, same seed, one run: the time
 * ratios say what each bought; the plan's predicted risk shows that the
 * exact ones change nothing and what the inexact ones cost. */
static int run_ablation(const options_t *o, const rc_scenario_t *s, const rc_mission_t *m) {
  static const variant_t variants[] = {
      {"defaults", 1, 1, RC_INTEGRATOR_CVODE, 0, 1, 0},
      {"no group-state sharing", 0, 1, RC_INTEGRATOR_CVODE, 0, 1, 0},
      {"rollouts step safe groups (RK4)", 1, 0, RC_INTEGRATOR_RK4, 0, 1, 0},
      {"rollouts step safe groups (CVODE)", 1, 0, RC_INTEGRATOR_CVODE, 0, 1, 0},
      {"neither shortcut (CVODE rollouts)", 0, 0, RC_INTEGRATOR_CVODE, 0, 1, 0},
      {"rollouts on all particles", 1, 1, RC_INTEGRATOR_CVODE, SIZE_MAX, 1, 0},
      {"no greedy seed, no local search (previous)", 1, 1, RC_INTEGRATOR_CVODE, 0, 1, 1},
  };
  const size_t n = o->particles[0];
  result_t r[sizeof variants / sizeof variants[0]];
  printf("reconf-bench --ablation: first decision, %zu particles, %llu iterations, median of %u\n",
         n, (unsigned long long)o->iterations, o->repeats);
  printf("%-40s %10s %10s %14s %12s\n", "variant", "median_s", "x_defaults", "group_steps",
         "plan_risk");
  for (size_t i = 0; i < sizeof variants / sizeof variants[0]; i++) {
    memset(&r[i], 0, sizeof r[i]);
    int rc = run_first_step(o, s, m, n, &variants[i], &r[i]);
    if (rc != 0) {
      return rc;
    }
    printf("%-40s %10.4f %10.2f %14llu %12.4f\n", variants[i].name, r[i].median_s,
           r[i].median_s / r[0].median_s, (unsigned long long)r[i].group_steps,
           r[i].summed_risk);
  }
  return 0;
}

/* Seconds per particle of one step of group g under configuration c at
 * step 0, from the root's states each time (copied in, not timed): the
 * median of 5 batches, each of at least 20 steps and 0.05 s; NAN when the
 * step fails. */
static double tight_step_s(bench_t *b, const rc_mission_t *m, size_t g, size_t c) {
  const rc_model_t model = rc_powerchain_model(b->tree);
  const size_t n = b->root.count;
  double batch[5];
  for (int k = 0; k < 5; k++) {
    double spent = 0.0;
    unsigned steps = 0;
    while (steps < 20 || spent < 0.05) {
      rc_particles_copy(&b->estimate, &b->root);
      const double t0 = app_monotonic_s();
      if (model.ops->step_group(model.self, &b->estimate, g, c, m, 0) != RC_OK) {
        return NAN;
      }
      spent += app_monotonic_s() - t0;
      steps++;
    }
    batch[k] = spent / ((double)steps * (double)n);
  }
  qsort(batch, 5, sizeof batch[0], compare_doubles);
  return batch[2];
}

/* The first decision against its floor (docs/performance.md, "A cost model
 * and the floor"): the least work a decision can do is to score, exactly on
 * all particles, one sequence to the mission's end for each configuration
 * the first step allows (that is what the answer compares), every group at
 * every step; priced at each group's step in a tight loop. The decision's
 * time over the floor is its work over that least work times its time per
 * particle group step over the tight loop's. */
static int run_cost_model(const options_t *o, const rc_scenario_t *s, const rc_mission_t *m) {
  const size_t n = o->particles[0];
  const rc_system_t *sys = &s->system;
  result_t r;
  memset(&r, 0, sizeof r);
  int rc = run_first_step(o, s, m, n, &default_variant, &r);
  bench_t b;
  rc = rc ? rc : bench_open(&b, o, s, n, &default_variant);
  if (rc != 0) {
    return rc;
  }
  static uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t first = rc_system_allowed_list(sys, 0, allowed);
  const size_t standard = (size_t)rc_system_standard(sys);
  double step_s = 0.0; /* one particle stepped once in every group */
  printf("reconf-bench --cost-model: %zu particles, %llu iterations, first decision (median of "
         "%u)\n",
         n, (unsigned long long)o->iterations, o->repeats);
  for (size_t g = 0; g < sys->groups; g++) {
    const double c = tight_step_s(&b, m, g, standard);
    if (!isfinite(c)) {
      fprintf(stderr, "%s: stepping group %s failed\n", prog, sys->group[g].name);
      bench_close(&b);
      return APP_EXIT_FAILURE;
    }
    step_s += c;
    printf("tight loop: group %-12s %8.3f us per particle step (%zu particles, the standard "
           "configuration, step 1)\n",
           sys->group[g].name, 1e6 * c, n);
  }
  bench_close(&b);
  const double least_work = (double)first * (double)m->steps * (double)n * (double)sys->groups;
  const double floor_s = (double)first * (double)m->steps * (double)n * step_s;
  const double per_step = r.work > 0 ? r.median_s / (double)r.work : 0.0;
  const double mean_step = step_s / (double)sys->groups;
  printf("decision: %.4f s; first plan %.4f, exact %.4f, tree %.4f, descent %.4f, restarts "
         "%.4f\n",
         r.median_s, r.phase_s[0], r.phase_s[1], r.phase_s[2], r.phase_s[3], r.phase_s[4]);
  printf("work: %llu particle group steps = %.1f x the least (%zu first configurations x %zu "
         "steps x %zu particles x %zu groups)\n",
         (unsigned long long)r.work, (double)r.work / least_work, first, m->steps, n,
         sys->groups);
  printf("time per particle group step: %.3f us in the decision, %.3f us in the tight loop "
         "(%.2f x)\n",
         1e6 * per_step, 1e6 * mean_step, mean_step > 0.0 ? per_step / mean_step : 0.0);
  printf("floor: %.5f s; decision / floor = %.0f\n", floor_s, r.median_s / floor_s);
  const rc_planner_stats_t *ps = &r.stats;
  printf("search: %llu iterations (last better at %llu, %llu exact replays), %llu particle group "
         "steps before the restarts, %llu in them; %llu restarts (%llu better); %llu local-search "
         "trials (%llu better); plan summed risk %.4f\n",
         (unsigned long long)ps->iterations, (unsigned long long)ps->tree_improved_at,
         (unsigned long long)ps->exact_replays,
         (unsigned long long)ps->work_before_kicks, (unsigned long long)ps->kick_work,
         (unsigned long long)ps->improve_kicks, (unsigned long long)ps->kick_wins,
         (unsigned long long)ps->improve_trials, (unsigned long long)ps->improvements,
         r.summed_risk);
  return 0;
}

static int bench_main(int argc, char **argv) {
  options_t o;
  int rc = parse_args(argc, argv, &o);
  if (rc >= 0) {
    return rc;
  }
  if (o.suite.dir != NULL) {
    o.suite.json = o.json;
    o.suite.memory_mib = o.shared.memory_mib;
    return bench_suite(prog, &o.suite);
  }
  static rc_scenario_t scenario;
  rc_mission_t mission;
  if (app_load_scenario(prog, o.shared.scenario_path, &scenario) != 0) {
    return APP_EXIT_USAGE;
  }
  if (rc_scenario_mission(&scenario, &mission) != RC_OK) {
    fprintf(stderr, "%s: the scenario's mission cannot be built\n", prog);
    return APP_EXIT_USAGE;
  }
  scenario_info_t info;
  describe(&o, &scenario, &info);
  if (o.ablation) {
    return run_ablation(&o, &scenario, &mission);
  }
  if (o.integrators) {
    return run_integrators(&o, &scenario, &mission);
  }
  if (o.cost_model) {
    return run_cost_model(&o, &scenario, &mission);
  }
  static result_t results[2 * MAX_CASES + 1];
  size_t count = 0;
  for (size_t i = 0; i < o.cases && rc < 0; i++) {
    int st = run_first_step(&o, &scenario, &mission, o.particles[i], &default_variant,
                            &results[count]);
    rc = st ? st : rc;
    count += st == 0;
  }
  const variant_t parallel = {"parallel", 1, 1, RC_INTEGRATOR_CVODE, 0, o.threads, 0};
  for (size_t i = 0; o.threads > 1 && i < o.cases && rc < 0; i++) {
    int st = run_first_step(&o, &scenario, &mission, o.particles[i], &parallel, &results[count]);
    rc = st ? st : rc;
    count += st == 0;
  }
  if (rc < 0 && o.mission_particles > 0) {
    int st = run_mission(&o, &scenario, &mission, &results[count]);
    rc = st ? st : rc;
    count += st == 0;
  }
  if (rc >= 0) {
    return rc;
  }
  if (o.json) {
    print_json(&o, &info, &scenario, results, count);
  } else {
    print_table(&o, &info, &scenario, results, count);
  }
  return 0;
}

/* Every exit goes through here: a failed write to stdout (a full disk, a
 * closed pipe) turns a success into exit status 1. */
int main(int argc, char **argv) { return app_stdout_status(prog, bench_main(argc, argv)); }
