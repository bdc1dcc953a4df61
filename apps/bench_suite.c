/* reconf-bench --suite: regret of each method on the plan-quality suite. */
#define _POSIX_C_SOURCE 200809L /* strtok_r */
#include "bench_suite.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app_common.h"
#include "plan_eval.h"
#include "suite.h"

#define MAX_METHODS 8
#define MAX_BUDGETS 6

/* A method: a baseline or a planner configuration. */
typedef struct {
  const char *name;
  const char *what;
  int planner;                                  /* 0: a baseline, budgets do not apply */
  void (*configure)(rc_planner_config_t *cfg); /* from the library's defaults */
  rc_integrator_kind_t rollout_integrator;
} method_t;

/* The paper's vanilla MCTSUP: uniform rollouts on every particle, c = 1 and
 * the most visited path as the answer. */
static void configure_vanilla(rc_planner_config_t *cfg) {
  cfg->rollout = RC_ROLLOUT_UNIFORM;
  cfg->exploration = 1.0;
  cfg->answer = RC_ANSWER_MOST_VISITED;
  cfg->rollout_particles = cfg->particles;
}

/* The defaults before the plan-quality work: balanced rollouts on 20
 * particles with exact replays, best-sequence answer, c = 0.1, and none of
 * the search improvements since. */
static void configure_previous(rc_planner_config_t *cfg) {
  cfg->rollout = RC_ROLLOUT_BALANCED;
  cfg->exploration = 0.1;
  cfg->answer = RC_ANSWER_BEST_SEQUENCE;
  cfg->improve = RC_IMPROVE_NONE;
  cfg->greedy_seed = 0;
}

static void configure_defaults(rc_planner_config_t *cfg) { (void)cfg; }

/* The defaults without restarts of the local search (the defaults of 0.2.0). */
static void configure_no_restarts(rc_planner_config_t *cfg) {
  cfg->improve_kicks = 0;
  cfg->improve_kick_share = 0.0;
}

/* The defaults with 16 restarts of the local search (what the kicks buy). */
static void configure_kicks(rc_planner_config_t *cfg) {
  cfg->improve_kicks = 16;
  cfg->improve_kick_share = 0.0; /* a count, not a work bound */
}

/* The defaults with the share alone bounding the restarts (0.2.0's): no
 * floor of restarts whatever their work. */
static void configure_no_floor(rc_planner_config_t *cfg) { cfg->improve_min_kicks = 0; }
static void configure_no_stall(rc_planner_config_t *cfg) { cfg->stall_iterations = 0; }
static void configure_stall2k(rc_planner_config_t *cfg) { cfg->stall_iterations = 2000; }

/* The defaults with restarts bounded by work instead of count: as many as
 * fit in a share of the work before them (improve_kick_share). */
static void kick_share(rc_planner_config_t *cfg, double share) {
  cfg->improve_kicks = RC_MAX_IMPROVE_KICKS;
  cfg->improve_kick_share = share;
}
static void configure_share10(rc_planner_config_t *cfg) { kick_share(cfg, 0.1); }
static void configure_share25(rc_planner_config_t *cfg) { kick_share(cfg, 0.25); }
static void configure_share50(rc_planner_config_t *cfg) { kick_share(cfg, 0.5); }
static void configure_share100(rc_planner_config_t *cfg) { kick_share(cfg, 1.0); }

/* The defaults with each other objective (docs/planner.md, "Objectives"). */
static void configure_summed(rc_planner_config_t *cfg) { cfg->objective = RC_OBJECTIVE_SUMMED_RISK; }
static void configure_success(rc_planner_config_t *cfg) {
  cfg->objective = RC_OBJECTIVE_MISSION_SUCCESS;
}
static void configure_time(rc_planner_config_t *cfg) {
  cfg->objective = RC_OBJECTIVE_TIME_TO_SHORTFALL;
}
static void configure_lexicographic(rc_planner_config_t *cfg) {
  cfg->objective = RC_OBJECTIVE_SUCCESS_THEN_TIME;
}
static void configure_steps(rc_planner_config_t *cfg) {
  cfg->objective = RC_OBJECTIVE_SUCCESS_THEN_STEPS;
}


static const method_t methods[] = {
    {"standard", "every unit, every step", 0, NULL, RC_INTEGRATOR_CVODE},
    {"greedy", "least step risk each step", 0, NULL, RC_INTEGRATOR_CVODE},
    {"vanilla", "the paper's MCTSUP: uniform rollouts, c = 1, most visited", 1, configure_vanilla,
     RC_INTEGRATOR_CVODE},
    {"previous", "the defaults before the suite: balanced rollouts, c = 0.1", 1,
     configure_previous, RC_INTEGRATOR_CVODE},
    {"defaults", "rc_planner_config_default, objective summed-risk (the suite's)", 1,
     configure_defaults, RC_INTEGRATOR_CVODE},
    {"norestarts", "the defaults without restarts of the local search (0.2.0)", 1,
     configure_no_restarts, RC_INTEGRATOR_CVODE},
    {"kicks", "the defaults with 16 restarts of the local search (improve_kicks)", 1,
     configure_kicks, RC_INTEGRATOR_CVODE},
    {"nofloor", "the defaults without the floor of 8 restarts (improve_min_kicks = 0)", 1,
     configure_no_floor, RC_INTEGRATOR_CVODE},
    {"nostall", "the defaults, the tree search running its whole budget (stall_iterations = 0)",
     1, configure_no_stall, RC_INTEGRATOR_CVODE},
    {"stall2k", "the defaults, the tree search ending after 2,000 iterations without a better "
     "sequence", 1, configure_stall2k, RC_INTEGRATOR_CVODE},
    {"share10", "the defaults with restarts within 0.1 of the work before them", 1,
     configure_share10, RC_INTEGRATOR_CVODE},
    {"share25", "the defaults with restarts within 0.25 of the work before them", 1,
     configure_share25, RC_INTEGRATOR_CVODE},
    {"share50", "the defaults with restarts within 0.5 of the work before them", 1,
     configure_share50, RC_INTEGRATOR_CVODE},
    {"share100", "the defaults with restarts within the work before them", 1, configure_share100,
     RC_INTEGRATOR_CVODE},
    {"rk4", "the defaults with RK4 rollouts (4 steps per mission step)", 1, configure_defaults,
     RC_INTEGRATOR_RK4},
    {"risk", "the defaults, objective summed-risk", 1, configure_summed,
     RC_INTEGRATOR_CVODE},
    {"success", "the defaults, objective mission-success", 1, configure_success,
     RC_INTEGRATOR_CVODE},
    {"time", "the defaults, objective time-to-shortfall", 1, configure_time,
     RC_INTEGRATOR_CVODE},
    {"lex", "the defaults, objective success-then-time", 1,
     configure_lexicographic, RC_INTEGRATOR_CVODE},
    {"steps", "the defaults, objective success-then-steps (the library's default)", 1,
     configure_steps,
     RC_INTEGRATOR_CVODE},
};
#define METHODS (sizeof methods / sizeof methods[0])

typedef struct {
  char name[16];
  uint64_t iterations; /* 0: deadline only */
  double deadline_ms;
} budget_t;

/* "10k", "10000", "100ms", "1s". */
static int parse_budget(const char *text, budget_t *b) {
  char *end;
  const double x = strtod(text, &end);
  if (end == text || !(x > 0.0) || x > 1e9 || strlen(text) >= sizeof b->name) {
    return -1;
  }
  snprintf(b->name, sizeof b->name, "%s", text);
  b->iterations = 0;
  b->deadline_ms = 0.0;
  if (strcmp(end, "k") == 0 || *end == '\0') {
    b->iterations = (uint64_t)(x * (*end ? 1000.0 : 1.0));
    return b->iterations > 0 && b->iterations <= UINT32_MAX ? 0 : -1;
  }
  if (strcmp(end, "ms") == 0 || strcmp(end, "s") == 0) {
    b->deadline_ms = x * (end[0] == 's' ? 1000.0 : 1.0);
    return b->deadline_ms <= 3.6e6 ? 0 : -1;
  }
  return -1;
}

/* One result: a method under a budget on a problem. */
typedef struct {
  double value, regret, seconds;
  double success, steps_met; /* of the plan, by the judge (plan_eval_survival) */
  uint64_t iterations;
  int done;
  int fell_back; /* the deadline passed before any answer: the standard plan, as reconfd does */
  int plan[RC_MAX_STEPS];
} cell_t;

typedef struct {
  const method_t *method[MAX_METHODS];
  size_t methods;
  budget_t budget[MAX_BUDGETS];
  size_t budgets;
} plan_t_list;

static int parse_lists(const char *prog, const bench_suite_options_t *o, plan_t_list *l) {
  char buf[256];
  const char *list = o->methods ? o->methods : "standard,greedy,vanilla,previous,defaults";
  if (strlen(list) >= sizeof buf || app_list_has_empty_entry(list)) {
    fprintf(stderr, "%s: --methods: a comma-separated list of names\n", prog);
    return -1;
  }
  snprintf(buf, sizeof buf, "%s", list);
  l->methods = 0;
  for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    size_t k = 0;
    while (k < METHODS && strcmp(methods[k].name, tok) != 0) {
      k++;
    }
    if (k == METHODS || l->methods == MAX_METHODS) {
      fprintf(stderr,
              "%s: --methods: unknown method '%s' (standard, greedy, vanilla, previous, "
              "defaults, norestarts, kicks, nofloor, share10, share25, share50, share100, rk4, risk, "
              "success, time, lex, steps)\n",
              prog, tok);
      return -1;
    }
    l->method[l->methods++] = &methods[k];
  }
  const char *budgets = o->budgets ? o->budgets : "10k,100ms,1s";
  if (strlen(budgets) >= sizeof buf || app_list_has_empty_entry(budgets)) {
    fprintf(stderr, "%s: --budgets: a comma-separated list (10k, 100ms, 1s)\n", prog);
    return -1;
  }
  snprintf(buf, sizeof buf, "%s", budgets);
  l->budgets = 0;
  for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    if (l->budgets == MAX_BUDGETS || parse_budget(tok, &l->budget[l->budgets]) != 0) {
      fprintf(stderr, "%s: --budgets: '%s' is not a budget (N or Nk iterations, Nms or Ns; at "
                      "most %d)\n", prog, tok, MAX_BUDGETS);
      return -1;
    }
    l->budgets++;
  }
  return 0;
}

static rc_status_t baseline_plan(const method_t *m, plan_eval_t *ev, int *plan) {
  if (strcmp(m->name, "standard") == 0) {
    plan_eval_standard(ev, plan);
    return RC_OK;
  }
  return plan_eval_greedy(ev, plan);
}

/* Plan the first decision with method m under budget b; the plan's value by
 * the judge into cell. */
static int run_cell(const char *prog, const bench_suite_options_t *o, const method_t *m,
                    const budget_t *b, suite_t *suite, size_t k, suite_case_t *c,
                    plan_eval_t *ev, cell_t *cell) {
  int plan[RC_MAX_STEPS];
  rc_status_t st;
  const double t0 = app_monotonic_s();
  cell->iterations = 0;
  if (!m->planner) {
    st = baseline_plan(m, ev, plan);
  } else {
    rc_planner_config_t cfg;
    rc_planner_config_default(&cfg, c->particles);
    /* The suite judges summed risk (docs/suite.md): every method plans for
     * it unless it names another objective. */
    cfg.objective = RC_OBJECTIVE_SUMMED_RISK;
    m->configure(&cfg);
    cfg.iterations = b->iterations;
    cfg.deadline_ms = b->deadline_ms;
    app_planner_t ap;
    int rc = app_planner_open(&ap, prog, &c->scenario, &cfg, m->rollout_integrator, 4,
                              o->memory_mib, 1);
    if (rc != 0) {
      app_planner_close(&ap);
      return rc;
    }
    rc_rng_t rng;
    rc_rng_seed(&rng, suite->problem[k].seed);
    st = app_planner_plan(&ap, &c->root.p, &c->mission, 0, rc_system_standard(&c->scenario.system),
                          &rng);
    if (st == RC_OK) {
      memcpy(plan, ap.plan->plan, c->mission.steps * sizeof *plan);
      cell->iterations = ap.plan->stats.iterations;
    }
    app_planner_close(&ap);
    cell->fell_back = st == RC_E_DEADLINE;
    if (cell->fell_back) {
      st = baseline_plan(&methods[0], ev, plan);
    }
  }
  cell->seconds = app_monotonic_s() - t0;
  int complete;
  st = st ? st : plan_eval_sequence(ev, plan, INFINITY, &cell->value, &complete);
  if (st != RC_OK) {
    fprintf(stderr, "%s: %s: %s: %s\n", prog, suite->problem[k].name, m->name, rc_strerror(st));
    return APP_EXIT_FAILURE;
  }
  plan_eval_survival(ev, plan, &cell->success, &cell->steps_met);
  cell->regret = cell->value - suite->problem[k].reference.value;
  if (fabs(cell->regret) < 1e-12) {
    cell->regret = 0.0; /* no "-0.0000" */
  }
  memcpy(cell->plan, plan, c->mission.steps * sizeof *plan);
  cell->done = 1;
  return 0;
}

/* Non-zero when one of the comma-separated parts of `list` is in `name`. */
static int name_matches(const char *list, const char *name) {
  for (const char *part = list; *part;) {
    const char *comma = strchr(part, ',');
    const size_t len = comma ? (size_t)(comma - part) : strlen(part);
    char piece[SUITE_NAME_MAX];
    if (len > 0 && len < sizeof piece) {
      memcpy(piece, part, len);
      piece[len] = '\0';
      if (strstr(name, piece) != NULL) {
        return 1;
      }
    }
    part += len + (comma != NULL);
  }
  return 0;
}

static int selected(const bench_suite_options_t *o, const suite_problem_t *p) {
  if (o->problem && !name_matches(o->problem, p->name)) {
    return 0;
  }
  return strcmp(o->split, "all") == 0 || (strcmp(o->split, "held_out") == 0) == p->held_out;
}

typedef struct {
  double sum, worst, seconds;
  size_t count, above; /* problems with regret above 0.005 */
  size_t fell_back;
} summary_t;

static void summarise(const cell_t *cells, size_t stride, size_t problems, const suite_t *s,
                      const bench_suite_options_t *o, int held_out, summary_t *out) {
  memset(out, 0, sizeof *out);
  for (size_t k = 0; k < problems; k++) {
    const cell_t *c = &cells[k * stride];
    if (!c->done || (held_out >= 0 && s->problem[k].held_out != held_out) ||
        !selected(o, &s->problem[k])) {
      continue;
    }
    out->sum += c->regret;
    out->worst = fmax(out->worst, c->regret);
    out->seconds += c->seconds;
    out->above += c->regret > 0.005;
    out->fell_back += (size_t)c->fell_back;
    out->count++;
  }
}

/* A split's mean regret, or "-" when no problem of that split was run. */
static void print_split_mean(const summary_t *split) {
  if (split->count == 0) {
    printf(" %9s", "-");
  } else {
    printf(" %9.4f", split->sum / (double)split->count);
  }
}

static void print_summary(const plan_t_list *l, const cell_t *cells, size_t stride,
                          const suite_t *s, const bench_suite_options_t *o) {
  printf("\n%-10s %-7s %9s %9s %9s %9s %9s %11s %10s %9s\n", "method", "budget", "mean",
         "worst", "tune", "held_out", "above", "mean_s", "problems", "fallback");
  for (size_t m = 0; m < l->methods; m++) {
    for (size_t b = 0; b < (l->method[m]->planner ? l->budgets : 1); b++) {
      summary_t all, tune, held;
      const cell_t *col = cells + m * MAX_BUDGETS + b;
      summarise(col, stride, s->count, s, o, -1, &all);
      summarise(col, stride, s->count, s, o, 0, &tune);
      summarise(col, stride, s->count, s, o, 1, &held);
      if (all.count == 0) {
        continue;
      }
      printf("%-10s %-7s %9.4f %9.4f", l->method[m]->name,
             l->method[m]->planner ? l->budget[b].name : "-", all.sum / (double)all.count,
             all.worst);
      print_split_mean(&tune);
      print_split_mean(&held);
      printf(" %9zu %11.3f %10zu %9zu\n", all.above, all.seconds / (double)all.count, all.count,
             all.fell_back);
    }
  }
  printf("(regret: summed risk minus the reference's; mean over the problems, worst, mean on "
         "each split;\n above: problems with regret > 0.005; mean_s: seconds per decision;\n"
         " fallback: decisions whose deadline passed before any answer, judged as the standard "
         "plan)\n");
}

static void print_json(const plan_t_list *l, const cell_t *cells, size_t stride,
                       const suite_t *s, const bench_suite_options_t *o) {
  printf("[");
  int first = 1;
  for (size_t k = 0; k < s->count; k++) {
    const suite_problem_t *p = &s->problem[k];
    for (size_t m = 0; m < l->methods; m++) {
      for (size_t b = 0; b < (l->method[m]->planner ? l->budgets : 1); b++) {
        const cell_t *c = &cells[k * stride + m * MAX_BUDGETS + b];
        if (!c->done || !selected(o, p)) {
          continue;
        }
        printf("%s\n {\"problem\": \"%s\", \"split\": \"%s\", \"method\": \"%s\", "
               "\"budget\": \"%s\", \"value\": %.6f, \"reference\": %.6f, \"proven\": %s, "
               "\"regret\": %.6f, \"seconds\": %.4f, \"iterations\": ",
               first ? "" : ",", p->name, p->held_out ? "held_out" : "tune", l->method[m]->name,
               l->method[m]->planner ? l->budget[b].name : "-", c->value, p->reference.value,
               p->reference.proven ? "true" : "false", c->regret, c->seconds);
        /* null, not 0, for the methods that do not search */
        if (l->method[m]->planner) {
          printf("%llu", (unsigned long long)c->iterations);
        } else {
          printf("null");
        }
        printf(", \"success\": %.6f, \"steps_met\": %.6f", c->success, c->steps_met);
        printf(", \"fell_back\": %s}", c->fell_back ? "true" : "false");
        first = 0;
      }
    }
  }
  printf("\n]\n");
}

/* Exit 1 when the checked method's mean or worst regret under any budget
 * passes the thresholds given. */
static int check(const char *prog, const plan_t_list *l, const cell_t *cells, size_t stride,
                 const suite_t *s, const bench_suite_options_t *o) {
  int rc = 0;
  for (size_t m = 0; m < l->methods; m++) {
    if (strcmp(l->method[m]->name, o->check_method) != 0) {
      continue;
    }
    for (size_t b = 0; b < (l->method[m]->planner ? l->budgets : 1); b++) {
      summary_t all;
      summarise(cells + m * MAX_BUDGETS + b, stride, s->count, s, o, -1, &all);
      const double mean = all.count ? all.sum / (double)all.count : 0.0;
      if ((o->check_mean > 0.0 && mean > o->check_mean) ||
          (o->check_worst > 0.0 && all.worst > o->check_worst)) {
        fprintf(stderr, "%s: %s at %s: mean regret %.4f, worst %.4f (limits %.4f, %.4f)\n", prog,
                o->check_method, l->method[m]->planner ? l->budget[b].name : "-", mean, all.worst,
                o->check_mean, o->check_worst);
        rc = APP_EXIT_FAILURE;
      }
    }
  }
  return rc;
}

/* Every plan of this problem in the references format, as candidates for
 * reconf-reference --previous. */
static void write_plans(FILE *f, const plan_t_list *l, const cell_t *row, const suite_t *s,
                        size_t k, const suite_case_t *c) {
  for (size_t m = 0; m < l->methods; m++) {
    for (size_t b = 0; b < (l->method[m]->planner ? l->budgets : 1); b++) {
      const cell_t *cell = &row[m * MAX_BUDGETS + b];
      char text[RC_MAX_STEPS * (RC_CONFIGURATION_NAME_MAX + 1)];
      suite_format_plan(&c->scenario.system, cell->plan, c->mission.steps, text, sizeof text);
      fprintf(f, "%s,%zu,%.6f,0,0,%s%s%s,%s\n", s->problem[k].name, c->particles, cell->value,
              l->method[m]->name, l->method[m]->planner ? "_" : "",
              l->method[m]->planner ? l->budget[b].name : "", text);
    }
  }
}

/* A method that beats the reference shows the reference is not the best
 * plan known: say so (reconf-reference --previous takes the plan in). */
static void warn_if_better(const char *prog, const suite_problem_t *p, const cell_t *cell,
                           const method_t *m) {
  if (cell->regret < -1e-9) {
    fprintf(stderr, "%s: %s: %s beats the reference by %.4f (%s)\n", prog, p->name, m->name,
            -cell->regret, p->reference.proven ? "the reference is proven: a bug" : "update it");
  }
}

int bench_suite(const char *prog, const bench_suite_options_t *o) {
  plan_t_list l;
  if (parse_lists(prog, o, &l) != 0) {
    return APP_EXIT_USAGE;
  }
  if (strcmp(o->split, "all") != 0 && strcmp(o->split, "tune") != 0 &&
      strcmp(o->split, "held_out") != 0) {
    fprintf(stderr, "%s: --split: all, tune or held_out\n", prog);
    return APP_EXIT_USAGE;
  }
  suite_t *s = malloc(sizeof *s);
  const size_t stride = MAX_METHODS * MAX_BUDGETS;
  cell_t *cells = calloc(SUITE_MAX_PROBLEMS * stride, sizeof *cells);
  if (s == NULL || cells == NULL) {
    free(s);
    free(cells);
    fprintf(stderr, "%s: out of memory\n", prog);
    return APP_EXIT_FAILURE;
  }
  int rc = suite_read(prog, o->dir, s) == 0 ? 0 : APP_EXIT_USAGE;
  FILE *plans = NULL;
  if (rc == 0 && o->plans_out) {
    plans = fopen(o->plans_out, "w");
    if (plans == NULL) {
      fprintf(stderr, "%s: %s: cannot write\n", prog, o->plans_out);
      rc = APP_EXIT_FAILURE;
    } else {
      fprintf(plans, "problem,particles,value,lower_bound,proven,method,plan\n");
    }
  }
  if (!o->json && rc == 0) {
    printf("reconf-bench --suite %s: %zu particles, first decision of each problem\n", o->dir,
           o->particles);
    printf("%-40s %6s %9s", "problem", "proven", "reference");
    for (size_t m = 0; m < l.methods; m++) {
      for (size_t b = 0; b < (l.method[m]->planner ? l.budgets : 1); b++) {
        char head[40];
        snprintf(head, sizeof head, "%s%s%s", l.method[m]->name, l.method[m]->planner ? "@" : "",
                 l.method[m]->planner ? l.budget[b].name : "");
        printf(" %16s", head);
      }
    }
    printf("\n");
  }
  size_t ran = 0;
  for (size_t k = 0; rc == 0 && k < s->count; k++) {
    if (!selected(o, &s->problem[k])) {
      continue;
    }
    if (!s->problem[k].reference.known || s->problem[k].reference.particles != o->particles) {
      fprintf(stderr, "%s: %s: no reference for %zu particles in %s/references.csv "
                      "(tools/suite_references makes them)\n", prog, s->problem[k].name,
              o->particles, o->dir);
      rc = APP_EXIT_USAGE;
      break;
    }
    suite_case_t c;
    rc = suite_case_open(prog, s, k, o->particles, &c);
    plan_eval_t *ev = rc ? NULL : plan_eval_create(&c.scenario.system, &c.mission, &c.root.p);
    if (rc == 0 && ev == NULL) {
      rc = APP_EXIT_FAILURE;
    }
    if (!o->json && rc == 0) {
      printf("%-40s %6s %9.4f", s->problem[k].name, s->problem[k].reference.proven ? "yes" : "no",
             s->problem[k].reference.value);
    }
    for (size_t m = 0; rc == 0 && m < l.methods; m++) {
      for (size_t b = 0; rc == 0 && b < (l.method[m]->planner ? l.budgets : 1); b++) {
        cell_t *cell = &cells[k * stride + m * MAX_BUDGETS + b];
        rc = run_cell(prog, o, l.method[m], &l.budget[b], s, k, &c, ev, cell);
        if (rc == 0) {
          warn_if_better(prog, &s->problem[k], cell, l.method[m]);
        }
        if (!o->json && rc == 0) {
          printf(" %16.4f", cell->regret);
          fflush(stdout);
        }
      }
    }
    if (!o->json && rc == 0) {
      printf("\n");
    }
    if (plans && rc == 0) {
      write_plans(plans, &l, &cells[k * stride], s, k, &c);
    }
    ran++;
    plan_eval_destroy(ev);
    suite_case_close(&c);
  }
  if (rc == 0 && ran == 0) {
    fprintf(stderr, "%s: no problem of %s selected\n", prog, o->dir);
    rc = APP_EXIT_USAGE;
  }
  if (rc == 0) {
    if (o->json) {
      print_json(&l, cells, stride, s, o);
    } else {
      print_summary(&l, cells, stride, s, o);
    }
    rc = check(prog, &l, cells, stride, s, o);
  }
  if (plans && fclose(plans) != 0 && rc == 0) {
    fprintf(stderr, "%s: %s: write failed\n", prog, o->plans_out);
    rc = APP_EXIT_FAILURE;
  }
  free(s);
  free(cells);
  return rc;
}
