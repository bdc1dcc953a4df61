/* reconf-bench: how fast the planner decides on the reference scenario, for
 * several particle counts, against the paper's Julia timings. */
#define _POSIX_C_SOURCE 200809L /* getrusage */

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "app_common.h"
#include "reconf/reconf.h"

static const char *prog = "reconf-bench";

/* Paper, Table 6: first decision at 100 particles and 10,000 iterations. */
#define PAPER_FIRST_DECISION_S 1303.4
#define MAX_CASES 8
#define MAX_REPEATS 100

/* One way of running the planner, for the ablation. */
typedef struct {
  const char *name;
  int share_leak_areas;
  int skip_irrelevant_engines;
  rc_integrator_kind_t rollout_integrator;
  size_t rollout_particles; /* 0: the library's default; SIZE_MAX: all */
  unsigned threads;         /* root-parallel searches; 0 or 1: one */
} variant_t;

static const variant_t default_variant = {"defaults", 1, 1, RC_INTEGRATOR_CVODE, 0, 1};

typedef struct {
  size_t particles[MAX_CASES];
  size_t cases;
  uint64_t iterations;
  unsigned repeats;
  unsigned warmup;
  size_t mission_particles; /* 0: no mission case */
  double memory_mib;
  uint64_t seed;
  int json;
  int ablation;
  int integrators;
  unsigned threads; /* parallel cases with this many threads; 1 = none */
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
  uint64_t leak_transitions; /* per repeat: set transitions that integrated the leak ODE */
  uint64_t reused_leak_steps; /* per repeat: tree steps that reused stored leak areas */
  size_t stored_sets, nodes;
  size_t arena_used, arena_size;
  long peak_rss_bytes;
  double summed_risk; /* mission: applied; first step: the plan's predicted */
} result_t;

static void usage(FILE *out) {
  fprintf(out,
          "usage: %s [options]\n"
          "Times the MCTSUP planner on the reference scenario: the first decision for each\n"
          "particle count, and the whole 16-step mission (--monitor none).\n"
          "\n"
          "  --particles LIST   comma-separated particle counts   [10,100,1000]\n"
          "  --iterations N     iterations per decision   [10000]\n"
          "  --repeats R        timed repeats per case, 1..%d   [5]\n"
          "  --warmup W         untimed decisions before them   [1]\n"
          "  --mission-particles N  particles of the mission case, 0 = none   [100]\n"
          "  --memory-mib M     planner arena per case   [64]\n"
          "  --seed S           seed of the particle sets and the search   [1]\n"
          "  --threads T        also time each first decision with T root-parallel\n"
          "                     searches (the same total iterations), 1 = not   [2]\n"
          "  --json             print one JSON array instead of the table\n"
          "  --ablation         instead: the first decision at the first particle count with\n"
          "                     each speed-up switched off in turn, as ratios in one run\n"
          "  --integrators      instead: leak-ODE integrators against a tight CVODE reference\n"
          "                     over whole missions (error and time per transition)\n"
          "  --help             this text\n",
          prog, MAX_REPEATS);
}

static int bad(const char *flag, const char *value, const char *why) {
  fprintf(stderr, "%s: %s '%s': %s (see --help)\n", prog, flag, value, why);
  return APP_EXIT_USAGE;
}

static int parse_list(const char *text, options_t *o) {
  char buf[256];
  snprintf(buf, sizeof buf, "%s", text);
  o->cases = 0;
  for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    uint64_t n;
    const char *why;
    if (o->cases == MAX_CASES) {
      return bad("--particles", text, "too many counts (at most 8)");
    }
    if (app_parse_u64(tok, 1, RC_MAX_PARTICLES, &n, &why) != 0) {
      return bad("--particles", text, why);
    }
    o->particles[o->cases++] = (size_t)n;
  }
  return o->cases ? -1 : bad("--particles", text, "empty list");
}

static int parse_args(int argc, char **argv, options_t *o) {
  enum { OPT_PARTICLES = 256, OPT_ITER, OPT_REPEATS, OPT_WARMUP, OPT_MISSION, OPT_MEM, OPT_SEED,
         OPT_JSON, OPT_ABLATION, OPT_INTEGRATORS, OPT_THREADS };
  static const struct option opts[] = {
      {"particles", required_argument, NULL, OPT_PARTICLES},
      {"iterations", required_argument, NULL, OPT_ITER},
      {"repeats", required_argument, NULL, OPT_REPEATS},
      {"warmup", required_argument, NULL, OPT_WARMUP},
      {"mission-particles", required_argument, NULL, OPT_MISSION},
      {"memory-mib", required_argument, NULL, OPT_MEM},
      {"seed", required_argument, NULL, OPT_SEED},
      {"json", no_argument, NULL, OPT_JSON},
      {"ablation", no_argument, NULL, OPT_ABLATION},
      {"integrators", no_argument, NULL, OPT_INTEGRATORS},
      {"threads", required_argument, NULL, OPT_THREADS},
      {"help", no_argument, NULL, 'h'},
      {NULL, 0, NULL, 0},
  };
  *o = (options_t){.particles = {10, 100, 1000}, .cases = 3, .iterations = 10000, .repeats = 5,
                   .warmup = 1, .mission_particles = 100, .memory_mib = 64.0, .seed = 1,
                   .threads = 2};
  opterr = 0;
  int c, rc;
  while ((c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
    uint64_t u;
    const char *why;
    switch (c) {
    case OPT_PARTICLES:
      if ((rc = parse_list(optarg, o)) >= 0) {
        return rc;
      }
      break;
    case OPT_ITER:
      if (app_parse_u64(optarg, 1, UINT32_MAX, &o->iterations, &why) != 0) {
        return bad("--iterations", optarg, why);
      }
      break;
    case OPT_REPEATS:
      if (app_parse_u64(optarg, 1, MAX_REPEATS, &u, &why) != 0) {
        return bad("--repeats", optarg, why);
      }
      o->repeats = (unsigned)u;
      break;
    case OPT_WARMUP:
      if (app_parse_u64(optarg, 0, 100, &u, &why) != 0) {
        return bad("--warmup", optarg, why);
      }
      o->warmup = (unsigned)u;
      break;
    case OPT_MISSION:
      if (app_parse_u64(optarg, 0, RC_MAX_PARTICLES, &u, &why) != 0) {
        return bad("--mission-particles", optarg, why);
      }
      o->mission_particles = (size_t)u;
      break;
    case OPT_MEM:
      if (app_parse_double(optarg, 0.001, 1e6, &o->memory_mib, &why) != 0) {
        return bad("--memory-mib", optarg, why);
      }
      break;
    case OPT_SEED:
      if (app_parse_u64(optarg, 0, UINT64_MAX, &o->seed, &why) != 0) {
        return bad("--seed", optarg, why);
      }
      break;
    case OPT_JSON:
      o->json = 1;
      break;
    case OPT_THREADS:
      if (app_parse_u64(optarg, 1, RC_MAX_THREADS, &u, &why) != 0) {
        return bad("--threads", optarg, why);
      }
      o->threads = (unsigned)u;
      break;
    case OPT_ABLATION:
      o->ablation = 1;
      break;
    case OPT_INTEGRATORS:
      o->integrators = 1;
      break;
    case 'h':
      usage(stdout);
      return 0;
    case ':':
      fprintf(stderr, "%s: option '%s' needs a value (see --help)\n", prog, argv[optind - 1]);
      return APP_EXIT_USAGE;
    default:
      fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, argv[optind - 1]);
      return APP_EXIT_USAGE;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "%s: unexpected argument '%s' (see --help)\n", prog, argv[optind]);
    return APP_EXIT_USAGE;
  }
  return -1;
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

/* Everything one case needs, for n particles. */
typedef struct {
  rc_propulsion_t *tree;
  void *root_mem, *estimate_mem;
  rc_particles_t root, estimate;
  app_planner_t ap;
} bench_t;

static void bench_close(bench_t *b) {
  app_planner_close(&b->ap);
  rc_propulsion_destroy(b->tree);
  free(b->root_mem);
  free(b->estimate_mem);
}

static int bench_open(bench_t *b, const options_t *o, const rc_scenario_t *s, size_t n,
                      const variant_t *v) {
  memset(b, 0, sizeof *b);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, n);
  cfg.iterations = o->iterations;
  cfg.share_leak_areas = v->share_leak_areas;
  cfg.skip_irrelevant_engines = v->skip_irrelevant_engines;
  if (v->rollout_particles > 0) {
    cfg.rollout_particles = v->rollout_particles < n ? v->rollout_particles : n;
  }
  b->tree = rc_propulsion_create(&s->propulsion, n);
  b->root_mem = malloc(rc_particles_bytes(n));
  b->estimate_mem = malloc(rc_particles_bytes(n));
  if (!b->tree || !b->root_mem || !b->estimate_mem) {
    fprintf(stderr, "%s: cannot reserve memory for %zu particles\n", prog, n);
    return APP_EXIT_FAILURE;
  }
  rc_rng_t rng;
  rc_rng_seed(&rng, o->seed);
  rc_particles_init(&b->root, n, b->root_mem, rc_particles_bytes(n));
  rc_particles_init(&b->estimate, n, b->estimate_mem, rc_particles_bytes(n));
  rc_particles_sample_prior(&b->root, n, s->initial_state, &s->priors, &rng);
  return app_planner_open(&b->ap, prog, s, &cfg, v->rollout_integrator, 4, o->memory_mib,
                          v->threads > 1 ? v->threads : 1);
}

/* One decision at the first step; the same seed every time, so the same work. */
static rc_status_t first_decision(bench_t *b, const options_t *o, const rc_mission_t *m) {
  rc_rng_t rng;
  rc_rng_seed(&rng, o->seed);
  return app_planner_plan(&b->ap, &b->root, m, 0, rc_configuration_standard(), &rng);
}

/* The whole mission: plan, apply, propagate (no monitor). */
static rc_status_t whole_mission(bench_t *b, const options_t *o, const rc_mission_t *m,
                                 double *seconds, double *step_s, double *summed_risk,
                                 uint64_t *iterations, uint64_t *particle_steps) {
  rc_rng_t rng;
  rc_rng_seed(&rng, o->seed);
  rc_particles_copy(&b->estimate, &b->root);
  rc_configuration_t previous = rc_configuration_standard();
  *seconds = *summed_risk = 0.0;
  *iterations = *particle_steps = 0;
  for (size_t t = 0; t < m->steps; t++) {
    rc_status_t st = app_planner_plan(&b->ap, &b->estimate, m, t, previous, &rng);
    st = st ? st
            : rc_propulsion_transition(b->tree, &b->estimate, &b->estimate, b->ap.plan->chosen,
                                       &m->demand[t]);
    if (st != RC_OK) {
      return st;
    }
    previous = b->ap.plan->chosen;
    step_s[t] = b->ap.plan->stats.seconds;
    *seconds += step_s[t];
    *iterations += b->ap.plan->stats.iterations;
    *particle_steps += b->ap.plan->stats.particle_steps;
    *summed_risk += rc_propulsion_risk(rc_propulsion_params(b->tree), &b->estimate, previous,
                                       &m->demand[t]);
  }
  return RC_OK;
}

static void fill_stats(result_t *r, const char *kind, size_t n, const rc_plan_t *plan) {
  r->kind = kind;
  r->leak_transitions = plan->stats.transitions;
  r->reused_leak_steps = plan->stats.reused_engine_steps;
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
    st = first_decision(&b, o, m);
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
  double all_steps[MAX_REPEATS * RC_MAX_STEPS];
  size_t steps_seen = 0;
  for (unsigned k = 0; rc == 0 && k < o->warmup + o->repeats; k++) {
    double seconds;
    rc_status_t st = whole_mission(&b, o, m, &seconds, step_s, &r->summed_risk, &r->iterations,
                                   &r->particle_steps);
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

/* Decision time relative to the first case with 100 particles, or 0. */
static double ratio_to_100(const result_t *r, const result_t *all, size_t count) {
  const result_t *base = first_step_case(100, all, count);
  return base ? r->median_s / base->median_s : 0.0;
}

static void print_table(const options_t *o, const result_t *r, size_t count) {
  printf("reconf-bench: reference scenario, %llu iterations, %u repeats after %u warm-up\n",
         (unsigned long long)o->iterations, o->repeats, o->warmup);
  printf("%-10s %9s %10s %10s %10s %13s %11s %11s %10s\n", "case", "particles", "median_s",
         "min_s", "x_paper", "iterations/s", "arena_MiB", "rss_MiB", "vs_100p");
  for (size_t i = 0; i < count; i++) {
    const int first = strcmp(r[i].kind, "mission") != 0;
    const double per_s = (double)r[i].iterations / r[i].median_s;
    printf("%-10s %9zu %10.4f %10.4f %10.0f %13.0f %11.2f %11.1f %10.2f\n", r[i].kind,
           r[i].particles, r[i].median_s, r[i].min_s,
           first ? PAPER_FIRST_DECISION_S / r[i].median_s : 0.0, per_s,
           (double)r[i].arena_used / (1 << 20), (double)r[i].peak_rss_bytes / (1 << 20),
           first ? ratio_to_100(&r[i], r, count) : 0.0);
    printf("%-10s %s: %zu nodes, %zu with stored states, %llu leak-ODE transitions, %llu "
           "reused\n",
           "", first ? "decision" : "last decision", r[i].nodes, r[i].stored_sets,
           (unsigned long long)r[i].leak_transitions, (unsigned long long)r[i].reused_leak_steps);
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
  printf("x_paper: the paper's first decision (%.1f s, 100 particles, Julia) over ours.\n",
         PAPER_FIRST_DECISION_S);
}

static void print_json(const options_t *o, const result_t *r, size_t count) {
  printf("[\n");
  for (size_t i = 0; i < count; i++) {
    const int first = strcmp(r[i].kind, "mission") != 0;
    printf("  {\"case\": \"%s\", \"particles\": %zu, \"threads\": %u, \"iterations\": %llu, "
           "\"repeats\": %u, "
           "\"decision_s_median\": %.6g, \"decision_s_min\": %.6g, "
           "\"iterations_per_s\": %.6g, \"particle_steps_per_s\": %.6g, "
           "\"arena_bytes\": %zu, \"arena_size_bytes\": %zu, \"peak_rss_bytes\": %ld",
           r[i].kind, r[i].particles, r[i].threads, (unsigned long long)o->iterations, o->repeats,
           first ? r[i].median_s : r[i].per_step_median_s, first ? r[i].min_s : r[i].per_step_min_s,
           (double)r[i].iterations / r[i].median_s, (double)r[i].particle_steps / r[i].median_s,
           r[i].arena_used, r[i].arena_size, r[i].peak_rss_bytes);
    printf(", \"nodes\": %zu, \"stored_sets\": %zu, \"leak_transitions\": %llu, "
           "\"reused_leak_steps\": %llu",
           r[i].nodes, r[i].stored_sets, (unsigned long long)r[i].leak_transitions,
           (unsigned long long)r[i].reused_leak_steps);
    if (first) {
      printf(", \"paper_s\": %.1f, \"speedup_vs_paper\": %.6g, \"time_vs_100_particles\": %.6g"
             ", \"plan_summed_risk\": %.6g",
             PAPER_FIRST_DECISION_S, PAPER_FIRST_DECISION_S / r[i].median_s,
             ratio_to_100(&r[i], r, count), r[i].summed_risk);
      const result_t *single = first_step_case(r[i].particles, r, count);
      if (strcmp(r[i].kind, "parallel") == 0 && single != NULL) {
        printf(", \"speedup_vs_1_thread\": %.6g", single->median_s / r[i].median_s);
      }
    } else {
      printf(", \"mission_s_median\": %.6g, \"mission_s_min\": %.6g, \"summed_risk\": %.6g",
             r[i].median_s, r[i].min_s, r[i].summed_risk);
    }
    printf("}%s\n", i + 1 < count ? "," : "");
  }
  printf("]\n");
}

/* The configuration of step t in mission pattern `k`: pattern 0 is the
 * standard configuration; the others cycle through all 9 from different
 * offsets, so single-engine high-demand steps (the hardest for the
 * integrators: the load saturates mid-step) are included. */
static rc_configuration_t pattern_config(int k, size_t t) {
  return k == 0 ? rc_configuration_standard() : rc_configuration_at((int)((t * 7 + (size_t)k) % 9));
}

typedef struct {
  const char *name;
  rc_integrator_kind_t kind;
  unsigned substeps;
} integrator_case_t;

/* Whole missions of every pattern for all particles, each integrator free
 * running (errors compound as they would in a rollout), compared with CVODE
 * at rel 1e-10 / abs 1e-14. */
static int run_integrators(const options_t *o, const rc_scenario_t *s, const rc_mission_t *m) {
  static const integrator_case_t cases[] = {
      {"CVODE (defaults)", RC_INTEGRATOR_CVODE, 1}, {"RK4, 2 steps", RC_INTEGRATOR_RK4, 2},
      {"RK4, 4 steps", RC_INTEGRATOR_RK4, 4},
      {"RK4, 8 steps", RC_INTEGRATOR_RK4, 8},       {"RK4, 16 steps", RC_INTEGRATOR_RK4, 16},
  };
  const size_t n = o->particles[0];
  rc_propulsion_params_t tight = s->propulsion;
  tight.engine.rel_tol = 1e-10;
  tight.engine.abs_tol_m2 = 1e-14;
  rc_propulsion_t *ref = rc_propulsion_create(&tight, n);
  rc_propulsion_t *prop = rc_propulsion_create(&s->propulsion, n);
  void *mem[3] = {malloc(rc_particles_bytes(n)), malloc(rc_particles_bytes(n)),
                  malloc(rc_particles_bytes(n))};
  if (!ref || !prop || !mem[0] || !mem[1] || !mem[2]) {
    fprintf(stderr, "%s: cannot reserve memory for %zu particles\n", prog, n);
    return APP_EXIT_FAILURE;
  }
  rc_particles_t root, a, b;
  rc_particles_init(&root, n, mem[0], rc_particles_bytes(n));
  rc_particles_init(&a, n, mem[1], rc_particles_bytes(n));
  rc_particles_init(&b, n, mem[2], rc_particles_bytes(n));
  rc_rng_t rng;
  rc_rng_seed(&rng, o->seed);
  rc_particles_sample_prior(&root, n, s->initial_state, &s->priors, &rng);
  printf("reconf-bench --integrators: %zu particles, 10 missions of %zu steps (standard and 9 "
         "cycles through all configurations)\n",
         n, m->steps);
  printf("%-32s %18s %16s %14s\n", "integrator", "max_leak_error_m2", "of_A_max", "us/transition");
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    rc_propulsion_set_integrator(prop, cases[c].kind, cases[c].substeps);
    double worst = 0.0, seconds = 0.0;
    size_t transitions = 0;
    for (int k = 0; k < 10; k++) {
      rc_particles_copy(&a, &root);
      rc_particles_copy(&b, &root);
      for (size_t t = 0; t < m->steps; t++) {
        rc_configuration_t cfg = pattern_config(k, t);
        rc_propulsion_transition(ref, &a, &a, cfg, &m->demand[t]);
        double t0 = app_monotonic_s();
        rc_status_t st = rc_propulsion_transition(prop, &b, &b, cfg, &m->demand[t]);
        seconds += app_monotonic_s() - t0;
        transitions++;
        if (st != RC_OK) {
          fprintf(stderr, "%s: %s failed: %s\n", prog, cases[c].name, rc_strerror(st));
          return APP_EXIT_FAILURE;
        }
        for (size_t i = 0; i < n; i++) {
          for (int d = RC_L1; d <= RC_L2; d++) {
            double e = fabs(b.state[d][i] - a.state[d][i]);
            worst = e > worst ? e : worst;
          }
        }
      }
    }
    printf("%-32s %18.3e %16.2e %14.1f\n", cases[c].name, worst,
           worst / s->propulsion.engine.max_leak_area_m2, 1e6 * seconds / (double)transitions);
  }
  rc_propulsion_destroy(ref);
  rc_propulsion_destroy(prop);
  free(mem[0]);
  free(mem[1]);
  free(mem[2]);
  return 0;
}

/* Each speed-up off in turn, same particles, same seed, one run: the time
 * ratios say what each bought; the plan's predicted risk shows that the
 * exact ones change nothing and what the inexact ones cost. */
static int run_ablation(const options_t *o, const rc_scenario_t *s, const rc_mission_t *m) {
  static const variant_t variants[] = {
      {"defaults", 1, 1, RC_INTEGRATOR_CVODE, 0, 1},
      {"no leak-area sharing", 0, 1, RC_INTEGRATOR_CVODE, 0, 1},
      {"rollouts integrate leaks (RK4)", 1, 0, RC_INTEGRATOR_RK4, 0, 1},
      {"rollouts integrate leaks (CVODE)", 1, 0, RC_INTEGRATOR_CVODE, 0, 1},
      {"neither shortcut (CVODE rollouts)", 0, 0, RC_INTEGRATOR_CVODE, 0, 1},
      {"rollouts on all particles", 1, 1, RC_INTEGRATOR_CVODE, SIZE_MAX, 1},
  };
  const size_t n = o->particles[0];
  result_t r[sizeof variants / sizeof variants[0]];
  printf("reconf-bench --ablation: first decision, %zu particles, %llu iterations, median of %u\n",
         n, (unsigned long long)o->iterations, o->repeats);
  printf("%-34s %10s %10s %14s %12s\n", "variant", "median_s", "x_defaults", "leak_ODE_sets",
         "plan_risk");
  for (size_t i = 0; i < sizeof variants / sizeof variants[0]; i++) {
    memset(&r[i], 0, sizeof r[i]);
    int rc = run_first_step(o, s, m, n, &variants[i], &r[i]);
    if (rc != 0) {
      return rc;
    }
    printf("%-34s %10.4f %10.2f %14llu %12.4f\n", variants[i].name, r[i].median_s,
           r[i].median_s / r[0].median_s, (unsigned long long)r[i].leak_transitions,
           r[i].summed_risk);
  }
  return 0;
}

int main(int argc, char **argv) {
  options_t o;
  int rc = parse_args(argc, argv, &o);
  if (rc >= 0) {
    return rc;
  }
  rc_scenario_t scenario;
  rc_mission_t mission;
  rc_scenario_default(&scenario);
  if (rc_scenario_mission(&scenario, &mission) != RC_OK) {
    fprintf(stderr, "%s: the reference mission cannot be built\n", prog);
    return APP_EXIT_FAILURE;
  }
  if (o.ablation) {
    return run_ablation(&o, &scenario, &mission);
  }
  if (o.integrators) {
    return run_integrators(&o, &scenario, &mission);
  }
  static result_t results[2 * MAX_CASES + 1];
  size_t count = 0;
  for (size_t i = 0; i < o.cases && rc < 0; i++) {
    int st = run_first_step(&o, &scenario, &mission, o.particles[i], &default_variant,
                            &results[count]);
    rc = st ? st : rc;
    count += st == 0;
  }
  const variant_t parallel = {"parallel", 1, 1, RC_INTEGRATOR_CVODE, 0, o.threads};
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
    print_json(&o, results, count);
  } else {
    print_table(&o, results, count);
  }
  return 0;
}
