/* reconf-propagation: how well prior particle sets of each kind (random,
 * scrambled Sobol: reconf/lowdisc.h) propagate uncertainty, measured against
 * a large random set taken as the truth (docs/propagation.md).
 *
 * 1. A reference set of --reference particles drawn at random with
 *    REFERENCE_SEED gives every plan's per-step risk.
 * 2. Error (the default): for each kind, each size of SIZES and seeds
 *    S..S+K-1, a root set is replayed under the same plans (the standard
 *    configuration, --plan, and with --mctsup the planner's closed-loop plan
 *    from 100 random particles, seed 1); the summed and per-step risks'
 *    errors against the reference are gathered as root mean squares.
 * 3. --quality: for each kind, size and seed, the closed loop of reconf-sim
 *    --policy mctsup --monitor none plans the mission from that root set;
 *    each plan is judged by its summed risk on the reference set.
 *
 * Output is one line per row of the tables (tools/propagation_table). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app_common.h"
#include "app_options.h"
#include "plan_eval.h"
#include "reconf/reconf.h"
#include "suite.h"

static const char *const prog = "reconf-propagation";

/* The truth's seed, "referenc": no seed of the runs compared can equal it. */
#define REFERENCE_SEED 0x7265666572656e63ULL
#define SIZES 5
static const size_t sizes[SIZES] = {25, 50, 100, 200, 400};
#define MAX_PLANS 3

typedef struct {
  app_shared_options_t shared; /* --scenario, --seed (the first), --memory-mib */
  const char *plan_text;
  const char *label;
  int mctsup;
  int quality;
  uint64_t seeds;
  size_t reference;
  uint64_t iterations;
} options_t;

#define OPT(field) offsetof(options_t, field)

static const app_option_t option_table[] = {
    APP_OPTION_SCENARIO,
    APP_OPTION_SEED,
    APP_OPTION_MEMORY_MIB,
    {.name = "label", .metavar = "NAME", .kind = APP_OPT_STRING, .offset = OPT(label),
     .def = "reference", .help = "the problem's name in the output"},
    {.name = "plan", .metavar = "CONFIGS", .kind = APP_OPT_STRING, .offset = OPT(plan_text),
     .help = "also this plan: configuration names separated by spaces   [none]"},
    {.name = "mctsup", .kind = APP_OPT_FLAG, .offset = OPT(mctsup),
     .help = "also the planner's plan from 100 random particles, seed 1"},
    {.name = "quality", .kind = APP_OPT_FLAG, .offset = OPT(quality),
     .help = "plan from each root set and judge the plans on the reference set"},
    {.name = "seeds", .metavar = "K", .kind = APP_OPT_U64, .offset = OPT(seeds), .umin = 2,
     .umax = 100000, .def = "100", .help = "root sets per kind and size (seeds S..S+K-1), %R"},
    {.name = "reference", .metavar = "N", .kind = APP_OPT_SIZE, .offset = OPT(reference),
     .umin = 400, .umax = RC_MAX_PARTICLES, .def = "10000",
     .help = "random particles of the reference set, %R"},
    {.name = "iterations", .metavar = "N", .kind = APP_OPT_U64, .offset = OPT(iterations),
     .umin = 1, .umax = 100000000, .def = "10000", .help = "planner iterations per step, %R"},
};

static const app_options_spec_t options_spec = {
    .prog = "reconf-propagation",
    .synopsis = "[options]",
    .description = "Risk estimates and plans from random and Sobol prior particle sets of\n"
                   "25 to 400 particles, against a large random reference set.",
    .epilogue = "docs/propagation.md explains the measurements; tools/propagation_table\n"
                "runs them on the reference scenario and suite problems.",
    .table = option_table,
    .count = sizeof option_table / sizeof option_table[0],
    .options_size = sizeof(options_t),
};

typedef struct {
  const rc_scenario_t *scenario;
  const rc_mission_t *mission;
  rc_powerchain_t *pc[SIZES + 1]; /* one per size, the last for the reference */
  eval_set_t root[SIZES + 1];
  unsigned *shorts; /* per reference particle: steps short */
  double memory_mib;
  uint64_t iterations;
} bench_t;

/* Step t of a plan (c = -1: nothing runs, risk 1) on `set`, in place. */
static rc_status_t replay_step(const bench_t *b, rc_powerchain_t *pc, rc_particles_t *set, int c,
                               size_t t, double *risk) {
  if (c < 0) {
    *risk = 1.0;
    return RC_OK;
  }
  const rc_demand_t *demand = &b->mission->demand[t];
  rc_status_t st = rc_powerchain_transition(pc, set, set, (size_t)c, demand);
  *risk = st == RC_OK ? rc_powerchain_risk(&b->scenario->system, set, (size_t)c, demand) : 1.0;
  return st;
}

/* The per-step risks of `plan` from the root set (replayed in `set`). */
static rc_status_t replay(const bench_t *b, rc_powerchain_t *pc, rc_particles_t *set,
                          const int *plan, double *risk) {
  rc_status_t st = RC_OK;
  for (size_t t = 0; st == RC_OK && t < b->mission->steps; t++) {
    st = replay_step(b, pc, set, plan[t], t, &risk[t]);
  }
  return st;
}

/* Draw root set `k` (size index, SIZES for the reference) of `kind`. */
static rc_status_t draw(bench_t *b, size_t k, rc_particle_set_t kind, uint64_t seed) {
  rc_rng_t rng;
  rc_rng_seed(&rng, seed);
  return rc_lowdisc_sample_prior(&b->root[k].p, b->root[k].p.capacity, &b->scenario->system,
                                 kind, &rng);
}

/* The closed-loop MCTSUP plan from root set `k` (monitor none, planner seed
 * `seed`, as reconf-sim --policy mctsup --monitor none). */
static int plan_mctsup(bench_t *b, size_t k, uint64_t seed, int *plan) {
  const rc_system_t *sys = &b->scenario->system;
  const size_t n = b->root[k].p.count;
  rc_status_t st;
  rc_sim_t *sim = rc_sim_create(sys, n, RC_SIM_MONITOR_NONE, NULL, &st);
  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, n);
  cfg.iterations = b->iterations;
  app_planner_t ap = {0};
  int rc = sim == NULL ? APP_EXIT_FAILURE
                       : app_planner_open(&ap, prog, b->scenario, &cfg, RC_INTEGRATOR_CVODE, 4,
                                          b->memory_mib, 1);
  st = rc != 0 ? RC_E_NO_MEMORY : rc_sim_start(sim, seed, &b->root[k].p);
  for (size_t t = 0; st == RC_OK && t < b->mission->steps; t++) {
    rc_sim_decision_t d;
    rc_sim_step_t out;
    st = rc_sim_step(sim, RC_SIM_MCTSUP, ap.planner, b->mission, t, &d, &out);
    plan[t] = d.configuration;
  }
  if (st != RC_OK && rc == 0) {
    fprintf(stderr, "%s: planning: %s\n", prog, rc_strerror(st));
    rc = APP_EXIT_FAILURE;
  }
  app_planner_close(&ap);
  rc_sim_destroy(sim);
  return rc;
}

typedef struct {
  const char *name;
  int plan[RC_MAX_STEPS];
  double truth[RC_MAX_STEPS];
  double truth_sum;
  double truth_se; /* the reference's own standard error of truth_sum */
} fixed_plan_t;

static double sum_of(const double *x, size_t n) {
  double s = 0.0;
  for (size_t i = 0; i < n; i++) {
    s += x[i];
  }
  return s;
}

/* The reference's per-step risks of a plan, and the standard error of
 * their sum: the summed risk is the mean over the reference particles of
 * the steps each is short, so its error is their sd / sqrt(R). */
static rc_status_t judge(bench_t *b, fixed_plan_t *p) {
  rc_particles_t *set = &b->root[SIZES].p;
  rc_status_t st = draw(b, SIZES, RC_PARTICLE_SET_RANDOM, REFERENCE_SEED);
  memset(b->shorts, 0, set->count * sizeof *b->shorts);
  for (size_t t = 0; st == RC_OK && t < b->mission->steps; t++) {
    int c = p->plan[t];
    st = replay_step(b, b->pc[SIZES], set, c, t, &p->truth[t]);
    for (size_t i = 0; st == RC_OK && i < set->count; i++) {
      b->shorts[i] += c < 0 || rc_powerchain_is_short(&b->scenario->system, set, i, (size_t)c,
                                                      &b->mission->demand[t]);
    }
  }
  const double n = (double)set->count;
  double sum = 0.0, ss = 0.0;
  for (size_t i = 0; i < set->count; i++) {
    sum += b->shorts[i];
    ss += (double)b->shorts[i] * b->shorts[i];
  }
  p->truth_sum = sum_of(p->truth, b->mission->steps);
  p->truth_se = sqrt(fmax(0.0, ss / n - (sum / n) * (sum / n)) / n);
  return st;
}

/* Error rows: "error LABEL PLAN TRUTH TRUTH_SE N KIND RMSE_SUM RMSE_STEP BIAS". */
static rc_status_t error_rows(bench_t *b, const options_t *o, const fixed_plan_t *p) {
  const size_t steps = b->mission->steps;
  for (size_t k = 0; k < SIZES; k++) {
    for (int kind = 0; kind < RC_PARTICLE_SETS; kind++) {
      double se_sum = 0.0, se_step = 0.0, bias = 0.0, risk[RC_MAX_STEPS];
      for (uint64_t s = 0; s < o->seeds; s++) {
        rc_status_t st = draw(b, k, (rc_particle_set_t)kind, o->shared.seed + s);
        st = st ? st : replay(b, b->pc[k], &b->root[k].p, p->plan, risk);
        if (st != RC_OK) {
          return st;
        }
        const double e = sum_of(risk, steps) - p->truth_sum;
        se_sum += e * e;
        bias += e;
        for (size_t t = 0; t < steps; t++) {
          se_step += (risk[t] - p->truth[t]) * (risk[t] - p->truth[t]);
        }
      }
      const double n = (double)o->seeds;
      printf("error %s %s %.4f %.4f %zu %s %.5f %.5f %+.5f\n", o->label, p->name, p->truth_sum,
             p->truth_se, sizes[k], rc_particle_set_name((rc_particle_set_t)kind), sqrt(se_sum / n),
             sqrt(se_step / (n * (double)steps)), bias / n);
      fflush(stdout);
    }
  }
  return RC_OK;
}

/* Quality rows: "quality LABEL N KIND MEAN CI95 SD" and, per size, the
 * paired difference "qualitydiff LABEL N MEAN CI95" (sobol - random). */
static int quality_rows(bench_t *b, const options_t *o) {
  static double value[RC_PARTICLE_SETS][100000];
  fixed_plan_t p = {.name = "planned"};
  for (size_t k = 0; k < SIZES; k++) {
    for (int kind = 0; kind < RC_PARTICLE_SETS; kind++) {
      double sum = 0.0, ss = 0.0;
      for (uint64_t s = 0; s < o->seeds; s++) {
        const uint64_t seed = o->shared.seed + s;
        int rc = draw(b, k, (rc_particle_set_t)kind, seed) != RC_OK
                     ? APP_EXIT_FAILURE
                     : plan_mctsup(b, k, seed, p.plan);
        if (rc != 0 || judge(b, &p) != RC_OK) {
          return APP_EXIT_FAILURE;
        }
        value[kind][s] = p.truth_sum;
        sum += p.truth_sum;
        ss += p.truth_sum * p.truth_sum;
      }
      const double n = (double)o->seeds, mean = sum / n;
      const double sd = sqrt(fmax(0.0, (ss - n * mean * mean) / (n - 1.0)));
      printf("quality %s %zu %s %.4f %.4f %.4f\n", o->label, sizes[k],
             rc_particle_set_name((rc_particle_set_t)kind), mean, 1.96 * sd / sqrt(n), sd);
      fflush(stdout);
    }
    double sum = 0.0, ss = 0.0;
    for (uint64_t s = 0; s < o->seeds; s++) {
      const double d = value[RC_PARTICLE_SET_SOBOL][s] - value[RC_PARTICLE_SET_RANDOM][s];
      sum += d;
      ss += d * d;
    }
    const double n = (double)o->seeds, mean = sum / n;
    const double sd = sqrt(fmax(0.0, (ss - n * mean * mean) / (n - 1.0)));
    printf("qualitydiff %s %zu %+.4f %.4f\n", o->label, sizes[k], mean, 1.96 * sd / sqrt(n));
  }
  return 0;
}

/* The fixed plans of the error rows. */
static int fixed_plans(bench_t *b, const options_t *o, fixed_plan_t *plans, size_t *count) {
  const rc_system_t *sys = &b->scenario->system;
  const size_t steps = b->mission->steps;
  plans[0].name = "standard";
  for (size_t t = 0; t < steps; t++) {
    plans[0].plan[t] = rc_system_fallback(sys, t);
  }
  *count = 1;
  char why[256];
  if (o->plan_text != NULL) {
    plans[*count].name = "best-known";
    if (suite_parse_plan(sys, o->plan_text, plans[*count].plan, steps, why, sizeof why) != 0) {
      fprintf(stderr, "%s: --plan: %s\n", prog, why);
      return APP_EXIT_USAGE;
    }
    (*count)++;
  }
  if (o->mctsup) {
    plans[*count].name = "mctsup";
    size_t k = 2; /* 100 particles */
    if (draw(b, k, RC_PARTICLE_SET_RANDOM, 1) != RC_OK || plan_mctsup(b, k, 1, plans[*count].plan)) {
      return APP_EXIT_FAILURE;
    }
    (*count)++;
  }
  return 0;
}

static int run(bench_t *b, const options_t *o) {
  if (o->quality) {
    return quality_rows(b, o);
  }
  fixed_plan_t plans[MAX_PLANS];
  size_t count = 0;
  int rc = fixed_plans(b, o, plans, &count);
  for (size_t i = 0; rc == 0 && i < count; i++) {
    char text[RC_MAX_STEPS * (RC_CONFIGURATION_NAME_MAX + 1)];
    suite_format_plan(&b->scenario->system, plans[i].plan, b->mission->steps, text, sizeof text);
    printf("plan %s %s %s\n", o->label, plans[i].name, text);
    if (judge(b, &plans[i]) != RC_OK || error_rows(b, o, &plans[i]) != RC_OK) {
      rc = APP_EXIT_FAILURE;
    }
  }
  return rc;
}

static void bench_close(bench_t *b) {
  for (size_t k = 0; k <= SIZES; k++) {
    rc_powerchain_destroy(b->pc[k]);
    eval_set_free(&b->root[k]);
  }
  free(b->shorts);
}

int main(int argc, char **argv) {
  options_t o;
  memset(&o, 0, sizeof o);
  int rc = app_options_parse(&options_spec, &o, argc, argv, NULL);
  if (rc >= 0) {
    return rc;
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
  bench_t b = {.scenario = &scenario, .mission = &mission, .memory_mib = o.shared.memory_mib,
               .iterations = o.iterations, .shorts = calloc(o.reference, sizeof(unsigned))};
  for (size_t k = 0; k <= SIZES; k++) {
    const size_t n = k < SIZES ? sizes[k] : o.reference;
    b.pc[k] = rc_powerchain_create(&scenario.system, n);
    if (b.shorts == NULL || b.pc[k] == NULL || eval_set_alloc(&scenario.system, n, &b.root[k]) != RC_OK) {
      fprintf(stderr, "%s: cannot reserve memory for %zu particles\n", prog, n);
      bench_close(&b);
      return APP_EXIT_FAILURE;
    }
  }
  rc = run(&b, &o);
  bench_close(&b);
  return rc;
}
