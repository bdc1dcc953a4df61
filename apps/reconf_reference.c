/* reconf-reference: the best plans of the plan-quality suite, found without
 * the planner (docs/suite.md). Per problem: the standard and greedy plans,
 * beam search ranked by cost plus an admissible bound, local search with
 * exact replays, and branch and bound with that bound, which proves the
 * optimum when it runs to the end. Prints references.csv on stdout. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app_common.h"
#include "app_options.h"
#include "plan_eval.h"
#include "suite.h"

static const char *prog = "reconf-reference";

/* Two-step moves change steps t and u with u - t at most this. */
#define PAIR_REACH 3

/* Ties within this are not improvements (risks are sums of multiples of 1/n). */
#define EPS 1e-9

typedef struct {
  app_shared_options_t shared; /* unused members: --seed is per problem */
  const char *suite_dir;
  const char *problem;
  size_t particles;
  size_t beam;
  uint64_t bnb_expansions;
  double bnb_seconds;
  double local_seconds;
  const char *previous; /* an earlier references.csv whose plans are candidates too */
} options_t;

#define OPT(field) offsetof(options_t, field)

static const app_option_t option_table[] = {
    {.name = "suite", .metavar = "DIR", .kind = APP_OPT_STRING, .offset = OPT(suite_dir),
     .def = "scenarios/suite", .help = "the suite: index.csv and one scenario per problem"},
    {.name = "problem", .metavar = "NAME", .kind = APP_OPT_STRING, .offset = OPT(problem),
     .help = "only this problem   [all]"},
    {.name = "particles", .metavar = "N", .kind = APP_OPT_SIZE, .offset = OPT(particles),
     .umin = 1, .umax = 10000, .def = "100", .help = "root particles, %R"},
    {.name = "beam", .metavar = "W", .kind = APP_OPT_SIZE, .offset = OPT(beam), .umin = 1,
     .umax = 4096, .def = "64", .help = "beam width, %R"},
    {.name = "bnb-expansions", .metavar = "N", .kind = APP_OPT_U64, .offset = OPT(bnb_expansions),
     .umin = 0, .umax = UINT64_MAX, .def = "200000",
     .help = "branch-and-bound node expansions before giving up the proof, 0 = none"},
    {.name = "bnb-seconds", .metavar = "S", .kind = APP_OPT_DOUBLE, .offset = OPT(bnb_seconds),
     .dmin = 0, .dmax = 1e6, .def = "120", .help = "and seconds per problem"},
    {.name = "local-seconds", .metavar = "S", .kind = APP_OPT_DOUBLE, .offset = OPT(local_seconds),
     .dmin = 0, .dmax = 1e6, .def = "120", .help = "local search seconds per problem"},
    {.name = "previous", .metavar = "FILE", .kind = APP_OPT_STRING, .offset = OPT(previous),
     .help = "plans of an earlier references.csv (or of reconf-bench --plans-out) are\n"
             "candidates too, judged again; the best is kept with its method   [none]"},
};

static const app_options_spec_t options_spec = {
    .prog = "reconf-reference",
    .synopsis = "[options] > references.csv",
    .description = "The best plans of the plan-quality suite, found without the planner:\n"
                   "standard, greedy, beam search, local search and branch and bound.",
    .epilogue = "Progress goes to stderr. docs/suite.md explains the methods and the file.",
    .table = option_table,
    .count = sizeof option_table / sizeof option_table[0],
    .options_size = sizeof(options_t),
};

/* The best plan so far and where it came from. */
typedef struct {
  double value;
  int plan[RC_MAX_STEPS];
  const char *method;
} best_t;

static void offer(best_t *best, const int *plan, size_t steps, double value, const char *method) {
  if (value < best->value - EPS) {
    best->value = value;
    memcpy(best->plan, plan, steps * sizeof *plan);
    best->method = method;
  }
}

/* --- beam search ------------------------------------------------------- */
typedef struct {
  double cost, rank;
  size_t parent; /* beam position of the parent */
  size_t slot;   /* where the child's states are, in the half being filled */
  int config;
} candidate_t;

static int by_rank(const void *a, const void *b) {
  const candidate_t *x = a, *y = b;
  if (x->rank != y->rank) {
    return (x->rank > y->rank) - (x->rank < y->rank);
  }
  return (x->slot > y->slot) - (x->slot < y->slot); /* a total order: the same run every time */
}

typedef struct {
  size_t pool;       /* sets per half */
  eval_set_t *sets;  /* two halves of `pool` sets */
  candidate_t *cand; /* pool */
  int (*plans)[RC_MAX_STEPS]; /* two halves of `width` plans */
  double *cost;               /* two halves of `width` costs */
  size_t *slot;               /* two halves of `width`: the beam's set slots */
} beam_work_t;

static void beam_free(beam_work_t *w) {
  for (size_t k = 0; w->sets && k < 2 * w->pool; k++) {
    eval_set_free(&w->sets[k]);
  }
  free(w->sets);
  free(w->cand);
  free(w->plans);
  free(w->cost);
  free(w->slot);
}

static size_t most_allowed(const plan_eval_t *ev) {
  size_t most = 1;
  for (size_t t = 0; t < plan_eval_steps(ev); t++) {
    const uint16_t *list;
    const size_t k = plan_eval_allowed(ev, t, &list);
    most = k > most ? k : most;
  }
  return most;
}

/* Keep the `width` best partial plans by cost plus bound, depth by depth,
 * every child of every kept plan scored exactly on all particles. */
static rc_status_t beam_search(plan_eval_t *ev, size_t width, best_t *best) {
  const size_t steps = plan_eval_steps(ev);
  beam_work_t w = {.pool = width * most_allowed(ev)};
  w.sets = calloc(2 * w.pool, sizeof *w.sets);
  w.cand = calloc(w.pool, sizeof *w.cand);
  w.plans = calloc(2 * width, sizeof *w.plans);
  w.cost = calloc(2 * width, sizeof *w.cost);
  w.slot = calloc(2 * width, sizeof *w.slot);
  rc_status_t st = w.sets && w.cand && w.plans && w.cost && w.slot ? RC_OK : RC_E_NO_MEMORY;
  for (size_t k = 0; st == RC_OK && k < 2 * w.pool; k++) {
    st = eval_set_new(ev, &w.sets[k]);
  }
  size_t beam = 1, half = 0; /* the beam's sets are in half `half` */
  st = st ? st : rc_particles_copy(&w.sets[0].p, plan_eval_root(ev));
  for (size_t t = 0; st == RC_OK && t < steps; t++) {
    const uint16_t *list;
    const size_t count = plan_eval_allowed(ev, t, &list);
    eval_set_t *from = w.sets + half * w.pool, *into = w.sets + (1 - half) * w.pool;
    size_t made = 0;
    for (size_t b = 0; st == RC_OK && b < beam; b++) {
      const rc_particles_t *parent = &from[w.slot[half * width + b]].p;
      for (size_t k = 0; st == RC_OK && k < (count ? count : 1); k++) {
        const int c = count ? list[k] : -1;
        double risk;
        st = plan_eval_step(ev, parent, &into[made].p, c, t, &risk);
        const double cost = w.cost[half * width + b] + risk;
        w.cand[made] = (candidate_t){cost, cost + plan_eval_bound_set(ev, &into[made].p, t + 1),
                                     b, made, c};
        made++;
      }
    }
    qsort(w.cand, made, sizeof *w.cand, by_rank);
    beam = made < width ? made : width;
    const size_t nh = 1 - half;
    for (size_t k = 0; k < beam; k++) {
      const candidate_t *x = &w.cand[k];
      memcpy(w.plans[nh * width + k], w.plans[half * width + x->parent], t * sizeof(int));
      w.plans[nh * width + k][t] = x->config;
      w.cost[nh * width + k] = x->cost;
      w.slot[nh * width + k] = x->slot;
    }
    half = nh;
  }
  for (size_t k = 0; st == RC_OK && k < beam; k++) {
    offer(best, w.plans[half * width + k], steps, w.cost[half * width + k], "beam");
  }
  beam_free(&w);
  return st;
}

/* --- local search with exact replays ------------------------------------ */
/* Change one step, or two steps at most PAIR_REACH apart, to any allowed
 * configuration; take every improvement at once and go on until a whole
 * pass finds none. Replays stop as soon as they cannot beat the best. */
static rc_status_t try_plan(plan_eval_t *ev, int *plan, double *value, int *improved) {
  double v;
  int complete;
  rc_status_t st = plan_eval_sequence(ev, plan, *value - EPS, &v, &complete);
  if (st == RC_OK && complete && v < *value - EPS) {
    *value = v;
    *improved = 1;
  }
  return st;
}

static rc_status_t one_step_pass(plan_eval_t *ev, int *plan, double *value, int *improved) {
  rc_status_t st = RC_OK;
  const size_t steps = plan_eval_steps(ev);
  for (size_t t = steps; st == RC_OK && t-- > 0;) { /* late steps first: cheap replays */
    const uint16_t *list;
    const size_t count = plan_eval_allowed(ev, t, &list);
    for (size_t k = 0; st == RC_OK && k < count; k++) {
      const int old = plan[t];
      int better = 0;
      plan[t] = list[k];
      st = old == list[k] ? RC_OK : try_plan(ev, plan, value, &better);
      if (!better) {
        plan[t] = old;
      }
      *improved |= better;
    }
  }
  return st;
}

static rc_status_t two_step_pass(plan_eval_t *ev, int *plan, double *value, int *improved,
                                 double deadline) {
  rc_status_t st = RC_OK;
  const size_t steps = plan_eval_steps(ev);
  for (size_t t = steps; st == RC_OK && t-- > 0;) {
    for (size_t u = t + 1; st == RC_OK && u < steps && u <= t + PAIR_REACH &&
                           app_monotonic_s() < deadline;
         u++) {
      const uint16_t *lt, *lu;
      const size_t ct = plan_eval_allowed(ev, t, &lt), cu = plan_eval_allowed(ev, u, &lu);
      for (size_t a = 0; st == RC_OK && a < ct; a++) {
        for (size_t b = 0; st == RC_OK && b < cu; b++) {
          const int old_t = plan[t], old_u = plan[u];
          if (lt[a] == old_t || lu[b] == old_u) {
            continue;
          }
          int better = 0;
          plan[t] = lt[a];
          plan[u] = lu[b];
          st = try_plan(ev, plan, value, &better);
          if (!better) {
            plan[t] = old_t;
            plan[u] = old_u;
          }
          *improved |= better;
        }
      }
    }
  }
  return st;
}

/* One configuration over a run of 2 to RUN_LENGTH steps. */
#define RUN_LENGTH 4

static rc_status_t run_pass(plan_eval_t *ev, int *plan, double *value, int *improved,
                            double deadline) {
  rc_status_t st = RC_OK;
  const size_t steps = plan_eval_steps(ev);
  for (size_t t = steps; st == RC_OK && t-- > 0 && app_monotonic_s() < deadline;) {
    const uint16_t *list;
    const size_t count = plan_eval_allowed(ev, t, &list);
    for (size_t k = 0; st == RC_OK && k < count; k++) {
      int trial[RC_MAX_STEPS];
      memcpy(trial, plan, steps * sizeof *plan);
      for (size_t u = t; st == RC_OK && u < steps && u < t + RUN_LENGTH; u++) {
        const uint16_t *lu;
        const size_t cu = plan_eval_allowed(ev, u, &lu);
        size_t j = 0;
        while (j < cu && lu[j] != list[k]) {
          j++;
        }
        if (j == cu) {
          break;
        }
        trial[u] = list[k];
        int better = 0;
        st = u > t ? try_plan(ev, trial, value, &better) : RC_OK;
        if (better) {
          memcpy(plan, trial, steps * sizeof *plan);
          *improved = 1;
        }
      }
    }
  }
  return st;
}

static rc_status_t local_search(plan_eval_t *ev, best_t *best, double seconds) {
  int plan[RC_MAX_STEPS];
  const size_t steps = plan_eval_steps(ev);
  memcpy(plan, best->plan, steps * sizeof *plan);
  double value = best->value;
  const double deadline = app_monotonic_s() + seconds;
  rc_status_t st = RC_OK;
  for (int improved = 1; st == RC_OK && improved && app_monotonic_s() < deadline;) {
    improved = 0;
    st = one_step_pass(ev, plan, &value, &improved);
    if (st == RC_OK && !improved) {
      st = run_pass(ev, plan, &value, &improved, deadline);
    }
    if (st == RC_OK && !improved) {
      st = two_step_pass(ev, plan, &value, &improved, deadline);
    }
  }
  const char *method = value < best->value - EPS ? "local_search" : best->method;
  if (st == RC_OK) {
    offer(best, plan, steps, value, method);
  }
  return st;
}

/* --- branch and bound --------------------------------------------------- */
/* Depth first, children in order of cost plus bound; a child whose cost
 * plus bound cannot beat the best plan is cut. It proves the optimum when
 * it finishes (and every transition kept the states monotone). */
typedef struct {
  plan_eval_t *ev;
  eval_set_t *sets;       /* steps x most: the children of each depth */
  candidate_t *cand;      /* steps x most */
  size_t most;
  int plan[RC_MAX_STEPS];
  best_t *best;
  uint64_t expansions, max_expansions;
  double deadline;
  int gave_up;
  double open_bound;      /* least cost + bound among the nodes given up on */
} bnb_t;

static rc_status_t bnb_visit(bnb_t *b, const rc_particles_t *set, size_t t, double cost) {
  const size_t steps = plan_eval_steps(b->ev);
  if (t == steps) {
    offer(b->best, b->plan, steps, cost, "branch_and_bound");
    return RC_OK;
  }
  if (b->expansions >= b->max_expansions || app_monotonic_s() > b->deadline) {
    b->gave_up = 1;
    b->open_bound = fmin(b->open_bound, cost + plan_eval_bound_set(b->ev, set, t));
    return RC_OK;
  }
  b->expansions++;
  const uint16_t *list;
  const size_t count = plan_eval_allowed(b->ev, t, &list);
  const size_t children = count ? count : 1;
  candidate_t *cand = b->cand + t * b->most;
  eval_set_t *sets = b->sets + t * b->most;
  rc_status_t st = RC_OK;
  for (size_t k = 0; st == RC_OK && k < children; k++) {
    const int c = count ? list[k] : -1;
    double risk;
    st = plan_eval_step(b->ev, set, &sets[k].p, c, t, &risk);
    cand[k] = (candidate_t){cost + risk, cost + risk + plan_eval_bound_set(b->ev, &sets[k].p, t + 1),
                            0, k, c};
  }
  qsort(cand, children, sizeof *cand, by_rank);
  for (size_t k = 0; st == RC_OK && k < children; k++) {
    if (cand[k].rank >= b->best->value - EPS) {
      break; /* sorted: no later child can do better */
    }
    b->plan[t] = cand[k].config;
    st = bnb_visit(b, &sets[cand[k].slot].p, t + 1, cand[k].cost);
  }
  return st;
}

static rc_status_t branch_and_bound(plan_eval_t *ev, best_t *best, const options_t *o,
                                    int *proven, double *lower_bound, uint64_t *expansions) {
  const size_t steps = plan_eval_steps(ev);
  bnb_t b = {.ev = ev, .most = most_allowed(ev), .best = best,
             .max_expansions = o->bnb_expansions, .deadline = app_monotonic_s() + o->bnb_seconds,
             .open_bound = INFINITY};
  b.sets = calloc(steps * b.most, sizeof *b.sets);
  b.cand = calloc(steps * b.most, sizeof *b.cand);
  rc_status_t st = b.sets && b.cand ? RC_OK : RC_E_NO_MEMORY;
  for (size_t k = 0; st == RC_OK && k < steps * b.most; k++) {
    st = eval_set_new(ev, &b.sets[k]);
  }
  st = st ? st : bnb_visit(&b, plan_eval_root(ev), 0, 0.0);
  for (size_t k = 0; b.sets && k < steps * b.most; k++) {
    eval_set_free(&b.sets[k]);
  }
  free(b.sets);
  free(b.cand);
  *expansions = b.expansions;
  *proven = st == RC_OK && !b.gave_up && plan_eval_monotone(ev);
  /* Without a proof the bound still holds over what was not cut: the least
   * of the best plan and the open nodes' bounds. */
  *lower_bound = *proven ? best->value : (plan_eval_monotone(ev) ? fmin(best->value, b.open_bound) : 0.0);
  return st;
}

/* --- plans from elsewhere ---------------------------------------------- */
#define MAX_CANDIDATES 4096

typedef struct {
  size_t count;
  size_t problem[MAX_CANDIDATES];
  suite_reference_t *row; /* MAX_CANDIDATES rows */
} candidates_t;

static int keep_candidate(void *user, size_t problem, const suite_reference_t *row) {
  candidates_t *c = user;
  if (c->count == MAX_CANDIDATES) {
    return -1;
  }
  c->problem[c->count] = problem;
  c->row[c->count++] = *row;
  return 0;
}

/* Offer every candidate plan of problem k (for this particle count). A
 * candidate's lower bound holds whoever found the plan: the largest is kept
 * in *bound, and *proven_value is the value of a proven one (or -1). */
static rc_status_t offer_candidates(const candidates_t *cands, size_t k, plan_eval_t *ev,
                                    const suite_case_t *c, best_t *best, double *bound,
                                    double *proven_value) {
  for (size_t i = 0; cands && i < cands->count; i++) {
    const suite_reference_t *r = &cands->row[i];
    if (cands->problem[i] != k || r->particles != c->particles) {
      continue;
    }
    int plan[RC_MAX_STEPS];
    char why[200];
    if (suite_parse_plan(&c->scenario.system, r->plan_text, plan, c->mission.steps, why,
                         sizeof why) != 0) {
      fprintf(stderr, "%s: a previous plan: %s\n", prog, why);
      return RC_E_PARSE;
    }
    double value;
    int complete;
    rc_status_t st = plan_eval_sequence(ev, plan, INFINITY, &value, &complete);
    if (st != RC_OK) {
      return st;
    }
    offer(best, plan, c->mission.steps, value, r->method);
    *bound = fmax(*bound, r->lower_bound);
    if (r->proven && fabs(value - r->value) < 1e-9) {
      *proven_value = value;
    }
  }
  return RC_OK;
}

/* --- one problem -------------------------------------------------------- */
static int solve(suite_t *suite, size_t k, const options_t *o, const candidates_t *cands) {
  suite_case_t c;
  int rc = suite_case_open(prog, suite, k, o->particles, &c);
  plan_eval_t *ev = rc ? NULL : plan_eval_create(&c.scenario.system, &c.mission, &c.root.p);
  if (rc == 0 && ev == NULL) {
    fprintf(stderr, "%s: %s: cannot set up the evaluator\n", prog, suite->problem[k].name);
    rc = APP_EXIT_FAILURE;
  }
  const double t0 = app_monotonic_s();
  const size_t steps = c.mission.steps;
  best_t best = {.value = INFINITY, .method = "none"};
  int plan[RC_MAX_STEPS];
  double value;
  int complete, proven = 0;
  double lower_bound = 0.0;
  uint64_t expansions = 0;
  rc_status_t st = RC_OK;
  if (rc == 0) {
    plan_eval_standard(ev, plan);
    st = plan_eval_sequence(ev, plan, INFINITY, &value, &complete);
    if (st == RC_OK) {
      offer(&best, plan, steps, value, "standard");
    }
    st = st ? st : plan_eval_greedy(ev, plan);
    st = st ? st : plan_eval_sequence(ev, plan, INFINITY, &value, &complete);
    if (st == RC_OK) {
      offer(&best, plan, steps, value, "greedy");
    }
    double known_bound = 0.0, proven_value = -1.0;
    st = st ? st : offer_candidates(cands, k, ev, &c, &best, &known_bound, &proven_value);
    st = st ? st : beam_search(ev, o->beam, &best);
    st = st || best.value == 0.0 ? st : local_search(ev, &best, o->local_seconds);
    if (st == RC_OK && best.value == 0.0) {
      proven = 1; /* no risk at all: nothing can do better */
    } else if (st == RC_OK && o->bnb_expansions > 0 && proven_value < 0.0) {
      st = branch_and_bound(ev, &best, o, &proven, &lower_bound, &expansions);
    }
    /* What earlier runs proved still holds: a proven optimum cannot be beaten. */
    if (st == RC_OK && proven_value >= 0.0) {
      if (best.value < proven_value - 1e-9) {
        fprintf(stderr, "%s: %s: a plan of %.6f beats the proven optimum %.6f\n", prog,
                suite->problem[k].name, best.value, proven_value);
        st = RC_E_SOLVER;
      }
      proven = 1;
    }
    lower_bound = proven ? best.value : fmax(lower_bound, fmin(known_bound, best.value));
    /* The judge's own replay of the answer, from scratch. */
    if (st == RC_OK) {
      plan_eval_t *check = plan_eval_create(&c.scenario.system, &c.mission, &c.root.p);
      st = check ? plan_eval_sequence(check, best.plan, INFINITY, &value, &complete)
                 : RC_E_NO_MEMORY;
      if (st == RC_OK && fabs(value - best.value) > 1e-12) {
        fprintf(stderr, "%s: %s: replay %.17g differs from %.17g\n", prog,
                suite->problem[k].name, value, best.value);
        st = RC_E_SOLVER;
      }
      plan_eval_destroy(check);
    }
    if (st != RC_OK) {
      fprintf(stderr, "%s: %s: %s\n", prog, suite->problem[k].name, rc_strerror(st));
      rc = APP_EXIT_FAILURE;
    }
  }
  if (rc == 0) {
    char text[sizeof best.plan / sizeof best.plan[0] * (RC_CONFIGURATION_NAME_MAX + 1)];
    suite_format_plan(&c.scenario.system, best.plan, steps, text, sizeof text);
    printf("%s,%zu,%.6f,%.6f,%d,%s,%s\n", suite->problem[k].name, o->particles, best.value,
           lower_bound, proven, best.method, text);
    fflush(stdout);
    fprintf(stderr, "%s: %-40s %2zu steps  %.4f (%s%s)  %llu expansions  %.1f s  %llu transitions\n",
            prog, suite->problem[k].name, steps, best.value, best.method,
            proven ? ", proven" : "", (unsigned long long)expansions, app_monotonic_s() - t0,
            (unsigned long long)plan_eval_transitions(ev));
  }
  plan_eval_destroy(ev);
  suite_case_close(&c);
  return rc;
}

int main(int argc, char **argv) {
  options_t o;
  memset(&o, 0, sizeof o);
  int rc = app_options_parse(&options_spec, &o, argc, argv, NULL);
  if (rc >= 0) {
    return app_stdout_status(prog, rc); /* --help or --version may not have been written */
  }
  suite_t *suite = malloc(sizeof *suite);
  if (suite == NULL) {
    fprintf(stderr, "%s: out of memory\n", prog);
    return APP_EXIT_FAILURE;
  }
  rc = suite_read(prog, o.suite_dir, suite) == 0 ? 0 : APP_EXIT_USAGE;
  candidates_t cands = {0};
  if (rc == 0 && o.previous != NULL) {
    cands.row = malloc(MAX_CANDIDATES * sizeof *cands.row);
    rc = cands.row == NULL ? APP_EXIT_FAILURE
                           : (suite_read_plans(prog, o.previous, suite, keep_candidate, &cands) == 0
                                  ? 0
                                  : APP_EXIT_USAGE);
  }
  if (rc == 0) {
    printf("problem,particles,value,lower_bound,proven,method,plan\n");
  }
  int found = o.problem == NULL;
  for (size_t k = 0; rc == 0 && k < suite->count; k++) {
    if (o.problem == NULL || strcmp(o.problem, suite->problem[k].name) == 0) {
      found = 1;
      rc = solve(suite, k, &o, &cands);
    }
  }
  if (rc == 0 && !found) {
    fprintf(stderr, "%s: no problem %s in %s/index.csv\n", prog, o.problem, o.suite_dir);
    rc = APP_EXIT_USAGE;
  }
  free(cands.row);
  free(suite);
  return app_stdout_status(prog, rc);
}
