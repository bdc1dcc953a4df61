/* reconf-sim: closed-loop mission simulator. Each step it asks a policy for
 * a configuration, applies it, advances the vehicle and reports the risk. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app_common.h"
#include "reconf/reconf.h"

static const char *prog = "reconf-sim";

typedef enum { POLICY_STANDARD } policy_t;
typedef enum { MONITOR_NONE } monitor_t;

typedef struct {
  const char *scenario_path;
  const char *csv_path;
  int dump_scenario;
  policy_t policy;
  monitor_t monitor;
  size_t particles;
  uint64_t seed;
} options_t;

static void usage(FILE *out) {
  fprintf(out,
          "usage: %s [options]\n"
          "Closed-loop simulation of a mission under a reconfiguration policy.\n"
          "\n"
          "  --scenario FILE    override the built-in reference scenario (docs/scenario.md)\n"
          "  --dump-scenario    print the effective scenario as a scenario file and exit\n"
          "  --policy NAME      standard: (E12, M12) every step   [standard]\n"
          "  --monitor NAME     none: the next estimate is the current particle set\n"
          "                     propagated under the applied configuration   [none]\n"
          "  --particles N      particles in the estimate, 1..%d   [100]\n"
          "  --seed S           seed of every random draw   [1]\n"
          "  --csv FILE         also write one CSV row per step to FILE\n"
          "  --help             this text\n"
          "\n"
          "Exit status: 0 done, 1 failure while running, 2 bad input.\n",
          prog, RC_MAX_PARTICLES);
}

static int bad_option(const char *flag, const char *value, const char *why) {
  fprintf(stderr, "%s: %s '%s': %s (see --help)\n", prog, flag, value, why);
  return APP_EXIT_USAGE;
}

/* Returns -1 to go on, or an exit status. */
static int parse_args(int argc, char **argv, options_t *o) {
  enum { OPT_SCENARIO = 256, OPT_DUMP, OPT_POLICY, OPT_MONITOR, OPT_PARTICLES, OPT_SEED, OPT_CSV };
  static const struct option long_opts[] = {
      {"scenario", required_argument, NULL, OPT_SCENARIO},
      {"dump-scenario", no_argument, NULL, OPT_DUMP},
      {"policy", required_argument, NULL, OPT_POLICY},
      {"monitor", required_argument, NULL, OPT_MONITOR},
      {"particles", required_argument, NULL, OPT_PARTICLES},
      {"seed", required_argument, NULL, OPT_SEED},
      {"csv", required_argument, NULL, OPT_CSV},
      {"help", no_argument, NULL, 'h'},
      {NULL, 0, NULL, 0},
  };
  *o = (options_t){.policy = POLICY_STANDARD, .monitor = MONITOR_NONE, .particles = 100, .seed = 1};
  opterr = 0;
  int c;
  while ((c = getopt_long(argc, argv, "h", long_opts, NULL)) != -1) {
    const char *why = NULL;
    uint64_t u = 0;
    switch (c) {
    case OPT_SCENARIO:
      o->scenario_path = optarg;
      break;
    case OPT_DUMP:
      o->dump_scenario = 1;
      break;
    case OPT_POLICY:
      if (strcmp(optarg, "standard") != 0) {
        return bad_option("--policy", optarg, "unknown policy (known: standard)");
      }
      o->policy = POLICY_STANDARD;
      break;
    case OPT_MONITOR:
      if (strcmp(optarg, "none") != 0) {
        return bad_option("--monitor", optarg, "unknown monitor (known: none)");
      }
      o->monitor = MONITOR_NONE;
      break;
    case OPT_PARTICLES:
      if (app_parse_u64(optarg, 1, RC_MAX_PARTICLES, &u, &why) != 0) {
        return bad_option("--particles", optarg,
                          strcmp(why, "out of range") == 0 ? "must be 1.." "100000" : why);
      }
      o->particles = (size_t)u;
      break;
    case OPT_SEED:
      if (app_parse_u64(optarg, 0, UINT64_MAX, &u, &why) != 0) {
        return bad_option("--seed", optarg, why);
      }
      o->seed = u;
      break;
    case OPT_CSV:
      o->csv_path = optarg;
      break;
    case 'h':
      usage(stdout);
      return 0;
    default:
      if (optopt) {
        fprintf(stderr, "%s: option '%s' needs a value or takes none (see --help)\n", prog,
                argv[optind - 1]);
      } else {
        fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, argv[optind - 1]);
      }
      return APP_EXIT_USAGE;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "%s: unexpected argument '%s' (see --help)\n", prog, argv[optind]);
    return APP_EXIT_USAGE;
  }
  return -1;
}

/* The quartiles of the four degradations at the end of a step. */
typedef struct {
  double q[RC_STATE_DIM][3];
} quartiles_t;

static void compute_quartiles(const rc_particles_t *set, double *scratch, quartiles_t *out) {
  static const double levels[3] = {0.25, 0.5, 0.75};
  for (int d = 0; d < RC_STATE_DIM; d++) {
    for (int k = 0; k < 3; k++) {
      out->q[d][k] = rc_particles_state_quantile(set, (rc_state_dim_t)d, levels[k], scratch);
    }
  }
}

static void print_header(void) {
  printf("%4s %9s %9s %-10s %6s %10s %10s %10s %10s\n", "step", "speed_mps", "power_kw",
         "config", "risk", "l1_med_m2", "l2_med_m2", "e1_median", "e2_median");
}

static void print_row(size_t step, const rc_mission_t *m, rc_configuration_t cfg, double risk,
                      const quartiles_t *q) {
  char cfg_text[16];
  snprintf(cfg_text, sizeof cfg_text, "(%s,%s)", rc_engines_name(cfg.engines),
           rc_motors_name(cfg.motors));
  printf("%4zu %9.2f %9.2f %-10s %6.3f %10.3e %10.3e %10.3e %10.3e\n", step + 1,
         m->speed_mps[step], m->demand[step].motor_power_kw, cfg_text, risk, q->q[RC_L1][1],
         q->q[RC_L2][1], q->q[RC_E1][1], q->q[RC_E2][1]);
}

static void csv_header(FILE *f) {
  fprintf(f, "step,speed_mps,power_kw,engines,motors,risk,l1_q25,l1_q50,l1_q75,l2_q25,l2_q50,"
             "l2_q75,e1_q25,e1_q50,e1_q75,e2_q25,e2_q50,e2_q75,decision_s\n");
}

static void csv_row(FILE *f, size_t step, const rc_mission_t *m, rc_configuration_t cfg,
                    double risk, const quartiles_t *q, double decision_s) {
  fprintf(f, "%zu,%.6g,%.6g,%s,%s,%.6g", step + 1, m->speed_mps[step],
          m->demand[step].motor_power_kw, rc_engines_name(cfg.engines),
          rc_motors_name(cfg.motors), risk);
  for (int d = 0; d < RC_STATE_DIM; d++) {
    for (int k = 0; k < 3; k++) {
      fprintf(f, ",%.9g", q->q[d][k]);
    }
  }
  fprintf(f, ",%.6g\n", decision_s);
}

/* The configuration the policy applies at `step`. */
static rc_configuration_t choose(const options_t *o, size_t step) {
  (void)step;
  switch (o->policy) {
  case POLICY_STANDARD:
    break;
  }
  return rc_configuration_standard();
}

static int dump_scenario(const rc_scenario_t *scenario) {
  size_t need = rc_scenario_dump(scenario, NULL, 0);
  char *text = malloc(need + 1);
  if (text == NULL) {
    fprintf(stderr, "%s: out of memory\n", prog);
    return APP_EXIT_FAILURE;
  }
  rc_scenario_dump(scenario, text, need + 1);
  fputs(text, stdout);
  free(text);
  return 0;
}

typedef struct {
  void *particle_mem;
  double *scratch;
  rc_propulsion_t *propulsion;
  FILE *csv;
} resources_t;

static void release(resources_t *r) {
  rc_propulsion_destroy(r->propulsion);
  free(r->particle_mem);
  free(r->scratch);
  if (r->csv && fclose(r->csv) != 0) {
    fprintf(stderr, "%s: error closing the CSV file\n", prog);
  }
}

static int run(const options_t *o, const rc_scenario_t *scenario, const rc_mission_t *mission,
               resources_t *r) {
  rc_particles_t estimate;
  rc_rng_t rng;
  rc_rng_seed(&rng, o->seed);
  rc_status_t st = rc_particles_init(&estimate, o->particles, r->particle_mem,
                                     rc_particles_bytes(o->particles));
  st = st ? st
          : rc_particles_sample_prior(&estimate, o->particles, scenario->initial_state,
                                      &scenario->priors, &rng);
  if (st != RC_OK) {
    fprintf(stderr, "%s: sampling the initial particle set: %s\n", prog, rc_strerror(st));
    return APP_EXIT_FAILURE;
  }
  printf("reconf-sim: %zu steps, %zu particles, seed %llu, policy standard, monitor none\n",
         mission->steps, o->particles, (unsigned long long)o->seed);
  print_header();
  if (r->csv) {
    csv_header(r->csv);
  }
  double summed_risk = 0.0;
  double last_risk = 0.0;
  for (size_t t = 0; t < mission->steps; t++) {
    rc_configuration_t cfg = choose(o, t);
    st = rc_propulsion_transition(r->propulsion, &estimate, &estimate, cfg, &mission->demand[t]);
    if (st != RC_OK) {
      fprintf(stderr, "%s: step %zu: transition failed: %s\n", prog, t + 1, rc_strerror(st));
      return APP_EXIT_FAILURE;
    }
    last_risk = rc_propulsion_risk(&scenario->propulsion, &estimate, cfg, &mission->demand[t]);
    summed_risk += last_risk;
    quartiles_t q;
    compute_quartiles(&estimate, r->scratch, &q);
    print_row(t, mission, cfg, last_risk, &q);
    if (r->csv) {
      csv_row(r->csv, t, mission, cfg, last_risk, &q, 0.0);
    }
  }
  printf("summary: summed risk %.4f, last-step risk %.4f over %zu steps\n", summed_risk,
         last_risk, mission->steps);
  return 0;
}

int main(int argc, char **argv) {
  options_t o;
  int rc = parse_args(argc, argv, &o);
  if (rc >= 0) {
    return rc;
  }
  rc_scenario_t scenario;
  if (app_load_scenario(prog, o.scenario_path, &scenario) != 0) {
    return APP_EXIT_USAGE;
  }
  if (o.dump_scenario) {
    return dump_scenario(&scenario);
  }
  rc_mission_t mission;
  if (rc_scenario_mission(&scenario, &mission) != RC_OK) {
    fprintf(stderr, "%s: the scenario's mission cannot be built\n", prog);
    return APP_EXIT_USAGE;
  }
  resources_t r = {0};
  if (o.csv_path && (r.csv = fopen(o.csv_path, "w")) == NULL) {
    fprintf(stderr, "%s: --csv '%s': cannot open for writing\n", prog, o.csv_path);
    return APP_EXIT_USAGE;
  }
  r.particle_mem = malloc(rc_particles_bytes(o.particles));
  r.scratch = malloc(o.particles * sizeof(double));
  r.propulsion = rc_propulsion_create(&scenario.propulsion, o.particles);
  if (!r.particle_mem || !r.scratch || !r.propulsion) {
    fprintf(stderr, "%s: cannot reserve memory for %zu particles\n", prog, o.particles);
    release(&r);
    return APP_EXIT_FAILURE;
  }
  rc = run(&o, &scenario, &mission, &r);
  release(&r);
  return rc;
}
