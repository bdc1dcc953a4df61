/* reconf-sim: closed-loop mission simulator. Each step it asks a policy for
 * a configuration, applies it, advances the vehicle and reports the risk. */
#define _POSIX_C_SOURCE 200809L /* strtok_r */

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app_common.h"
#include "daemon_link.h"
#include "reconf/reconf.h"

static const char *prog = "reconf-sim";

typedef enum { POLICY_STANDARD, POLICY_GREEDY, POLICY_MCTSUP, POLICY_DAEMON } policy_t;
static const char *const policy_names[] = {"standard", "greedy", "mctsup", "daemon"};
#define POLICY_COUNT 4
typedef enum { MONITOR_NONE, MONITOR_PF } monitor_t;

typedef struct {
  const char *scenario_path;
  const char *csv_path;
  int dump_scenario;
  policy_t policy;
  monitor_t monitor;
  size_t particles;
  uint64_t seed;
  rc_planner_config_t planner;
  int rollout_particles_given;
  double memory_mib;
  rc_integrator_kind_t rollout_integrator;
  unsigned rk4_substeps;
  unsigned threads;            /* root-parallel searches of the planner */
  const char *lcm_url;
  double daemon_timeout_ms;
  policy_t policies[POLICY_COUNT]; /* --policy a,b,...: the evaluation's policies */
  size_t policy_count;
  uint64_t runs;               /* --runs N: a Monte Carlo evaluation; 0 = one mission */
  uint64_t shard_index;        /* --shard K/M: runs with index % M == K - 1 */
  uint64_t shard_count;
  int quiet;                   /* no per-step table (evaluations) */
  const char *mission_update; /* STEP:SPEEDS, checked against the scenario in main */
  size_t update_step;         /* 1-based; 0 = no update */
  size_t update_count;
  double update_speeds[RC_MAX_STEPS];
} options_t;

static void usage(FILE *out) {
  fprintf(out,
          "usage: %s [options]\n"
          "Closed-loop simulation of a mission under a reconfiguration policy.\n"
          "\n"
          "  --scenario FILE    override the built-in reference scenario (docs/scenario.md)\n"
          "  --dump-scenario    print the effective scenario as a scenario file and exit\n"
          "  --policy NAME      standard: (E12, M12) every step;\n"
          "                     greedy: least step risk, then least added degradation;\n"
          "                     mctsup: plan every step with the MCTSUP planner;\n"
          "                     daemon: ask reconfd over LCM each step   [standard]\n"
          "  --monitor NAME     pf: a true vehicle drawn from the priors degrades under the\n"
          "                     applied configuration, is read with noise, and a particle\n"
          "                     filter's particles are the estimate (docs/monitor.md);\n"
          "                     none: the next estimate is the current particle set\n"
          "                     propagated under the applied configuration   [pf]\n"
          "  --particles N      particles in the estimate, 1..%d   [100]\n"
          "  --seed S           seed of every random draw   [1]\n"
          "  --csv FILE         also write one CSV row per step to FILE\n"
          "evaluation (docs/results.md):\n"
          "  --runs N           N closed-loop missions, seeds S..S+N-1, each with its own\n"
          "                     true vehicle, for every policy of --policy a,b,...; --csv\n"
          "                     then gets one row per run and policy\n"
          "  --shard K/M        only the runs whose index modulo M is K-1 (merge the CSVs\n"
          "                     with tools/merge_eval)\n"
          "  --mission-update STEP:SPEEDS  from step STEP (1-based) on, the mission's speeds\n"
          "                     become SPEEDS (m/s, comma-separated, one per step to the\n"
          "                     end); sent to reconfd with --policy daemon\n"
          "planner (mctsup; docs/planner.md):\n"
          "  --iterations N     iterations per decision, 0 = deadline only   [10000]\n"
          "  --deadline-ms MS   wall-clock budget per decision, 0 = none   [0]\n"
          "  --rollout NAME     uniform, feasible, standard or balanced   [balanced]\n"
          "  --rollout-particles N  particles in rollouts   [20, or --particles if fewer]\n"
          "  --exploration C    UCT constant relative to the return range   [0.1]\n"
          "  --exact-margin X   with --rollout-particles below --particles: replay a\n"
          "                     sequence on all particles when its estimate is within X\n"
          "                     of the best exact return   [0.05]\n"
          "  --objective NAME   summed-risk or mission-success   [summed-risk]\n"
          "  --change-penalty X reward penalty per configuration change   [0]\n"
          "  --memory-mib M     planner arena size in MiB   [64]\n"
          "  --rollout-integrator NAME  leak ODE in rollouts: cvode or rk4   [cvode]\n"
          "  --rk4-substeps N   RK4 steps per mission step   [4]\n"
          "  --threads T        root-parallel searches, 1..16, each with 1/T of the\n"
          "                     iterations and of the arena   [1]\n"
          "daemon (reconfd with its default channels; docs/deployment.md):\n"
          "  --lcm-url URL      LCM provider   [udpm://239.255.76.67:7667?ttl=0]\n"
          "  --daemon-timeout-ms MS  wait for each answer, then fall back to (E12,M12)\n"
          "                     with a warning   [60000]\n"
          "  --help             this text\n"
          "\n"
          "Exit status: 0 done, 1 failure while running, 2 bad input.\n",
          prog, RC_MAX_PARTICLES);
}

static int bad_option(const char *flag, const char *value, const char *why) {
  fprintf(stderr, "%s: %s '%s': %s (see --help)\n", prog, flag, value, why);
  return APP_EXIT_USAGE;
}

/* "a,b,c": known, distinct policy names. */
static int parse_policies(const char *text, options_t *o) {
  char buf[128];
  snprintf(buf, sizeof buf, "%s", text);
  o->policy_count = 0;
  for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok;
       tok = strtok_r(NULL, ",", &save)) {
    int found = -1;
    for (int i = 0; i < POLICY_COUNT; i++) {
      found = strcmp(tok, policy_names[i]) == 0 ? i : found;
    }
    for (size_t k = 0; found >= 0 && k < o->policy_count; k++) {
      found = o->policies[k] == (policy_t)found ? -1 : found;
    }
    if (found < 0 || o->policy_count == POLICY_COUNT) {
      return -1;
    }
    o->policies[o->policy_count++] = (policy_t)found;
  }
  if (o->policy_count == 0) {
    return -1;
  }
  o->policy = o->policies[0];
  return 0;
}

/* "K/M" with 1 <= K <= M. */
static int parse_shard(const char *text, options_t *o) {
  char buf[64];
  snprintf(buf, sizeof buf, "%s", text);
  char *slash = strchr(buf, '/');
  const char *why;
  if (slash == NULL) {
    return -1;
  }
  *slash = '\0';
  if (app_parse_u64(buf, 1, 1000000, &o->shard_index, &why) != 0 ||
      app_parse_u64(slash + 1, 1, 1000000, &o->shard_count, &why) != 0 ||
      o->shard_index > o->shard_count) {
    return -1;
  }
  return 0;
}

/* "STEP:S1,S2,...": the step and the speeds, each checked; the count is
 * checked against the mission once the scenario is known. */
static int parse_mission_update(const char *text, options_t *o, const char **why) {
  char buf[2048];
  if (strlen(text) >= sizeof buf) {
    *why = "too long";
    return -1;
  }
  snprintf(buf, sizeof buf, "%s", text);
  char *colon = strchr(buf, ':');
  uint64_t step;
  if (colon == NULL) {
    *why = "expected STEP:SPEEDS, e.g. 10:6.1,6.1";
    return -1;
  }
  *colon = '\0';
  if (app_parse_u64(buf, 1, RC_MAX_STEPS, &step, why) != 0) {
    return -1;
  }
  o->update_count = 0;
  for (char *save = NULL, *tok = strtok_r(colon + 1, ",", &save); tok;
       tok = strtok_r(NULL, ",", &save)) {
    if (o->update_count == RC_MAX_STEPS) {
      *why = "more speeds than the longest mission";
      return -1;
    }
    if (app_parse_double(tok, 0.0, 1e3, &o->update_speeds[o->update_count++], why) != 0) {
      return -1;
    }
  }
  if (o->update_count == 0) {
    *why = "no speeds";
    return -1;
  }
  o->update_step = (size_t)step;
  o->mission_update = text;
  return 0;
}

/* Returns -1 to go on, or an exit status. */
static int parse_args(int argc, char **argv, options_t *o) {
  enum {
    OPT_SCENARIO = 256, OPT_DUMP, OPT_POLICY, OPT_MONITOR, OPT_PARTICLES, OPT_SEED, OPT_CSV,
    OPT_ITERATIONS, OPT_DEADLINE, OPT_ROLLOUT, OPT_ROLLOUT_PARTICLES, OPT_EXPLORATION,
    OPT_OBJECTIVE, OPT_CHANGE_PENALTY, OPT_MEMORY, OPT_ROLLOUT_INTEGRATOR, OPT_RK4_SUBSTEPS,
    OPT_LCM_URL, OPT_DAEMON_TIMEOUT, OPT_MISSION_UPDATE, OPT_RUNS, OPT_SHARD, OPT_THREADS, OPT_EXACT_MARGIN
  };
  static const struct option long_opts[] = {
      {"scenario", required_argument, NULL, OPT_SCENARIO},
      {"dump-scenario", no_argument, NULL, OPT_DUMP},
      {"policy", required_argument, NULL, OPT_POLICY},
      {"monitor", required_argument, NULL, OPT_MONITOR},
      {"particles", required_argument, NULL, OPT_PARTICLES},
      {"seed", required_argument, NULL, OPT_SEED},
      {"csv", required_argument, NULL, OPT_CSV},
      {"iterations", required_argument, NULL, OPT_ITERATIONS},
      {"deadline-ms", required_argument, NULL, OPT_DEADLINE},
      {"rollout", required_argument, NULL, OPT_ROLLOUT},
      {"rollout-particles", required_argument, NULL, OPT_ROLLOUT_PARTICLES},
      {"exploration", required_argument, NULL, OPT_EXPLORATION},
      {"objective", required_argument, NULL, OPT_OBJECTIVE},
      {"change-penalty", required_argument, NULL, OPT_CHANGE_PENALTY},
      {"memory-mib", required_argument, NULL, OPT_MEMORY},
      {"rollout-integrator", required_argument, NULL, OPT_ROLLOUT_INTEGRATOR},
      {"rk4-substeps", required_argument, NULL, OPT_RK4_SUBSTEPS},
      {"lcm-url", required_argument, NULL, OPT_LCM_URL},
      {"daemon-timeout-ms", required_argument, NULL, OPT_DAEMON_TIMEOUT},
      {"mission-update", required_argument, NULL, OPT_MISSION_UPDATE},
      {"runs", required_argument, NULL, OPT_RUNS},
      {"shard", required_argument, NULL, OPT_SHARD},
      {"threads", required_argument, NULL, OPT_THREADS},
      {"exact-margin", required_argument, NULL, OPT_EXACT_MARGIN},
      {"help", no_argument, NULL, 'h'},
      {NULL, 0, NULL, 0},
  };
  *o = (options_t){.policy = POLICY_STANDARD, .policies = {POLICY_STANDARD}, .policy_count = 1,
                   .shard_index = 1, .shard_count = 1, .monitor = MONITOR_PF, .particles = 100, .seed = 1,
                   .memory_mib = 64.0, .rollout_integrator = RC_INTEGRATOR_CVODE,
                   .rk4_substeps = 4, .threads = 1, .lcm_url = "udpm://239.255.76.67:7667?ttl=0",
                   .daemon_timeout_ms = 60000.0};
  rc_planner_config_default(&o->planner, o->particles);
  opterr = 0;
  int c;
  /* The leading ':' makes getopt tell a missing value (':') from an unknown
   * option ('?'). */
  while ((c = getopt_long(argc, argv, ":h", long_opts, NULL)) != -1) {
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
      if (parse_policies(optarg, o) != 0) {
        return bad_option("--policy", optarg,
                          "unknown policy, or one named twice (known: standard, greedy, mctsup, "
                          "daemon; "
                          "a comma-separated list with --runs)");
      }
      break;
    case OPT_RUNS:
      if (app_parse_u64(optarg, 1, 1000000, &o->runs, &why) != 0) {
        return bad_option("--runs", optarg, why);
      }
      break;
    case OPT_SHARD:
      if (parse_shard(optarg, o) != 0) {
        return bad_option("--shard", optarg, "expected K/M with 1 <= K <= M");
      }
      break;
    case OPT_ITERATIONS:
      if (app_parse_u64(optarg, 0, UINT32_MAX, &u, &why) != 0) {
        return bad_option("--iterations", optarg, why);
      }
      o->planner.iterations = u;
      break;
    case OPT_DEADLINE:
      if (app_parse_double(optarg, 0.0, 1e9, &o->planner.deadline_ms, &why) != 0) {
        return bad_option("--deadline-ms", optarg, why);
      }
      break;
    case OPT_ROLLOUT:
      if (rc_rollout_policy_parse(optarg, &o->planner.rollout) != RC_OK) {
        return bad_option("--rollout", optarg,
                          "unknown rollout policy (known: uniform, feasible, standard, balanced)");
      }
      break;
    case OPT_ROLLOUT_PARTICLES:
      if (app_parse_u64(optarg, 1, RC_MAX_PARTICLES, &u, &why) != 0) {
        return bad_option("--rollout-particles", optarg, why);
      }
      o->planner.rollout_particles = (size_t)u;
      o->rollout_particles_given = 1;
      break;
    case OPT_EXPLORATION:
      if (app_parse_double(optarg, 0.0, 1e6, &o->planner.exploration, &why) != 0) {
        return bad_option("--exploration", optarg, why);
      }
      break;
    case OPT_OBJECTIVE:
      if (strcmp(optarg, "summed-risk") == 0) {
        o->planner.objective = RC_OBJECTIVE_SUMMED_RISK;
      } else if (strcmp(optarg, "mission-success") == 0) {
        o->planner.objective = RC_OBJECTIVE_MISSION_SUCCESS;
      } else {
        return bad_option("--objective", optarg,
                          "unknown objective (known: summed-risk, mission-success)");
      }
      break;
    case OPT_CHANGE_PENALTY:
      if (app_parse_double(optarg, 0.0, 1e6, &o->planner.change_penalty, &why) != 0) {
        return bad_option("--change-penalty", optarg, why);
      }
      break;
    case OPT_ROLLOUT_INTEGRATOR:
      if (strcmp(optarg, "cvode") == 0) {
        o->rollout_integrator = RC_INTEGRATOR_CVODE;
      } else if (strcmp(optarg, "rk4") == 0) {
        o->rollout_integrator = RC_INTEGRATOR_RK4;
      } else {
        return bad_option("--rollout-integrator", optarg, "unknown integrator (known: cvode, rk4)");
      }
      break;
    case OPT_RK4_SUBSTEPS:
      if (app_parse_u64(optarg, 1, 1000, &u, &why) != 0) {
        return bad_option("--rk4-substeps", optarg, why);
      }
      o->rk4_substeps = (unsigned)u;
      break;
    case OPT_EXACT_MARGIN:
      if (app_parse_double(optarg, 0.0, 1e6, &o->planner.exact_margin, &why) != 0) {
        return bad_option("--exact-margin", optarg, why);
      }
      break;
    case OPT_THREADS:
      if (app_parse_u64(optarg, 1, RC_MAX_THREADS, &u, &why) != 0) {
        return bad_option("--threads", optarg, why);
      }
      o->threads = (unsigned)u;
      break;
    case OPT_MISSION_UPDATE:
      if (parse_mission_update(optarg, o, &why) != 0) {
        return bad_option("--mission-update", optarg, why);
      }
      break;
    case OPT_LCM_URL:
      o->lcm_url = optarg;
      break;
    case OPT_DAEMON_TIMEOUT:
      if (app_parse_double(optarg, 1.0, 1e9, &o->daemon_timeout_ms, &why) != 0) {
        return bad_option("--daemon-timeout-ms", optarg, why);
      }
      break;
    case OPT_MEMORY:
      if (app_parse_double(optarg, 0.001, 1e6, &o->memory_mib, &why) != 0) {
        return bad_option("--memory-mib", optarg, why);
      }
      break;
    case OPT_MONITOR:
      if (strcmp(optarg, "none") == 0) {
        o->monitor = MONITOR_NONE;
      } else if (strcmp(optarg, "pf") == 0) {
        o->monitor = MONITOR_PF;
      } else {
        return bad_option("--monitor", optarg, "unknown monitor (known: pf, none)");
      }
      break;
    case OPT_PARTICLES:
      if (app_parse_u64(optarg, 1, RC_MAX_PARTICLES, &u, &why) != 0) {
        char range[32];
        snprintf(range, sizeof range, "must be 1..%d", RC_MAX_PARTICLES);
        return bad_option("--particles", optarg, strcmp(why, "out of range") == 0 ? range : why);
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
    case ':':
      fprintf(stderr, "%s: option '%s' needs a value (see --help)\n", prog, argv[optind - 1]);
      return APP_EXIT_USAGE;
    default:
      if (optopt && strncmp(argv[optind - 1], "--", 2) == 0) {
        /* a known long option that takes no value, given one with '=' */
        const char *arg = argv[optind - 1];
        fprintf(stderr, "%s: option '%.*s' takes no value (see --help)\n", prog,
                (int)strcspn(arg, "="), arg);
      } else if (optopt) {
        fprintf(stderr, "%s: unknown option '-%c' (see --help)\n", prog, optopt);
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
  if (o->policy_count > 1 && o->runs == 0) {
    fprintf(stderr, "%s: several policies need --runs N (see --help)\n", prog);
    return APP_EXIT_USAGE;
  }
  for (size_t k = 0; o->runs && k < o->policy_count; k++) {
    if (o->policies[k] == POLICY_DAEMON) {
      fprintf(stderr, "%s: --runs evaluates in-process policies, not daemon\n", prog);
      return APP_EXIT_USAGE;
    }
  }
  if (o->runs && (o->csv_path == NULL)) {
    fprintf(stderr, "%s: --runs needs --csv FILE for the per-run results\n", prog);
    return APP_EXIT_USAGE;
  }
  o->planner.particles = o->particles;
  if (!o->rollout_particles_given) { /* the library's default for this particle count */
    rc_planner_config_t d;
    rc_planner_config_default(&d, o->particles);
    o->planner.rollout_particles = d.rollout_particles;
  }
  const char *why = NULL;
  if (rc_planner_config_check(&o->planner, &why) != RC_OK) {
    fprintf(stderr, "%s: planner settings: %s (see --help)\n", prog, why);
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
  printf("%4s %9s %9s %-10s %6s %10s %10s %10s %10s %10s %5s\n", "step", "speed_mps",
         "power_kw", "config", "risk", "l1_med_m2", "l2_med_m2", "e1_median", "e2_median",
         "decision_s", "short");
}

/* `true_short`: 1 or 0 for the true vehicle, -1 when there is none. */
static void print_row(size_t step, const rc_mission_t *m, rc_configuration_t cfg, double risk,
                      const quartiles_t *q, double decision_s, int true_short) {
  char cfg_text[16];
  snprintf(cfg_text, sizeof cfg_text, "(%s,%s)", rc_engines_name(cfg.engines),
           rc_motors_name(cfg.motors));
  printf("%4zu %9.2f %9.2f %-10s %6.3f %10.3e %10.3e %10.3e %10.3e %10.4f %5s\n", step + 1,
         m->speed_mps[step], m->demand[step].motor_power_kw, cfg_text, risk, q->q[RC_L1][1],
         q->q[RC_L2][1], q->q[RC_E1][1], q->q[RC_E2][1], decision_s,
         true_short < 0 ? "-" : (true_short ? "YES" : "no"));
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
  void *particle_mem;  /* the estimate */
  void *scratch_mem;   /* greedy's candidate set */
  double *scratch;     /* quantiles */
  rc_propulsion_t *propulsion;
  app_planner_t planner; /* only for --policy mctsup */
  daemon_link_t *link;   /* only for --policy daemon */
  /* --monitor pf: the true vehicle (one particle) and the filter */
  void *truth_mem;
  rc_particles_t truth;
  rc_propulsion_t *truth_propulsion;
  rc_filter_t *filter;
  char mission_id[40];
  FILE *csv;
} resources_t;

/* Returns APP_EXIT_FAILURE when the CSV file could not be completed. */
static int release(resources_t *r) {
  app_planner_close(&r->planner);
  daemon_link_close(r->link);
  rc_filter_destroy(r->filter);
  rc_propulsion_destroy(r->truth_propulsion);
  free(r->truth_mem);
  rc_propulsion_destroy(r->propulsion);
  free(r->particle_mem);
  free(r->scratch_mem);
  free(r->scratch);
  if (r->csv && fclose(r->csv) != 0) {
    fprintf(stderr, "%s: error writing the CSV file: %s\n", prog, strerror(errno));
    return APP_EXIT_FAILURE;
  }
  return 0;
}

/* Everything a run needs, reserved before the mission starts. */
static int reserve(const options_t *o, const rc_scenario_t *scenario, resources_t *r) {
  const size_t n = o->particles;
  r->particle_mem = malloc(rc_particles_bytes(n));
  r->scratch_mem = malloc(rc_particles_bytes(n));
  r->scratch = malloc(n * sizeof(double));
  r->propulsion = rc_propulsion_create(&scenario->propulsion, n);
  if (!r->particle_mem || !r->scratch_mem || !r->scratch || !r->propulsion) {
    fprintf(stderr, "%s: cannot reserve memory for %zu particles\n", prog, n);
    return APP_EXIT_FAILURE;
  }
  if (o->monitor == MONITOR_PF) {
    rc_monitor_params_t mp;
    rc_monitor_params_default(&mp);
    r->truth_mem = malloc(rc_particles_bytes(1));
    r->truth_propulsion = rc_propulsion_create(&scenario->propulsion, 1);
    r->filter = rc_filter_create(&mp, &scenario->priors, r->propulsion, n);
    if (!r->truth_mem || !r->truth_propulsion || !r->filter ||
        rc_particles_init(&r->truth, 1, r->truth_mem, rc_particles_bytes(1)) != RC_OK) {
      fprintf(stderr, "%s: cannot reserve the health monitor\n", prog);
      return APP_EXIT_FAILURE;
    }
  }
  if (o->policy == POLICY_DAEMON) {
    char why[256];
    snprintf(r->mission_id, sizeof r->mission_id, "reconf-sim-%llu", (unsigned long long)o->seed);
    r->link = daemon_link_open(o->lcm_url, o->daemon_timeout_ms, why, sizeof why);
    if (r->link == NULL ||
        daemon_link_send_mission(r->link, r->mission_id, scenario->speed_mps, scenario->steps, 0,
                                 why, sizeof why) != 0) {
      fprintf(stderr, "%s: --policy daemon: %s\n", prog, why);
      return APP_EXIT_FAILURE;
    }
    return 0;
  }
  int wants_planner = 0;
  for (size_t k = 0; k < o->policy_count; k++) {
    wants_planner = wants_planner || o->policies[k] == POLICY_MCTSUP;
  }
  if (!wants_planner) {
    return 0;
  }
  return app_planner_open(&r->planner, prog, scenario, &o->planner, o->rollout_integrator,
                          o->rk4_substeps, o->memory_mib, o->threads);
}

/* The configuration the policy applies at step t, and its decision time. */
static rc_status_t choose(const options_t *o, resources_t *r, const rc_particles_t *estimate,
                          const rc_mission_t *mission, size_t t, rc_configuration_t previous,
                          rc_rng_t *rng, rc_configuration_t *cfg, double *decision_s) {
  *decision_s = 0.0;
  switch (o->policy) {
  case POLICY_GREEDY: {
    rc_particles_t candidate;
    rc_status_t st = rc_particles_init(&candidate, o->particles, r->scratch_mem,
                                       rc_particles_bytes(o->particles));
    return st ? st
              : rc_greedy_choose(r->propulsion, estimate, &mission->demand[t], &candidate, cfg,
                                 NULL);
  }
  case POLICY_MCTSUP: {
    rc_plan_t *plan = r->planner.plan;
    rc_status_t st = app_planner_plan(&r->planner, estimate, mission, t, previous, rng);
    *decision_s = plan->stats.seconds;
    *cfg = plan->chosen;
    return st;
  }
  case POLICY_DAEMON: {
    char why[256];
    int code = 0;
    if (daemon_link_decide(r->link, r->mission_id, estimate, t, cfg, &code, decision_s, why,
                           sizeof why) != 0) {
      fprintf(stderr, "%s: warning: step %zu: %s; applying (E12,M12)\n", prog, t + 1, why);
      *cfg = rc_configuration_standard();
    } else if (code != 0) {
      fprintf(stderr, "%s: warning: step %zu: reconfd fell back (status %d)\n", prog, t + 1,
              code);
    }
    (void)previous, (void)rng;
    return RC_OK;
  }
  case POLICY_STANDARD:
    break;
  }
  *cfg = rc_configuration_standard();
  return RC_OK;
}

/* Streams of their own for the true vehicle and the monitor, so that the
 * estimate's prior draws and the planner's stream do not depend on them. */
#define TRUTH_STREAM 0x7472756576656869ULL   /* "truevehi" */
#define MONITOR_STREAM 0x6d6f6e69746f7273ULL /* "monitors" */

/* Advance the estimate (and the true vehicle) through step t under cfg. */
static rc_status_t advance(const options_t *o, const rc_scenario_t *scenario,
                           const rc_mission_t *mission, resources_t *r, rc_particles_t *estimate,
                           size_t t, rc_configuration_t cfg, rc_rng_t *truth_rng,
                           rc_rng_t *monitor_rng, int *true_short) {
  const rc_demand_t *demand = &mission->demand[t];
  *true_short = -1;
  if (o->monitor == MONITOR_NONE) {
    return rc_propulsion_transition(r->propulsion, estimate, estimate, cfg, demand);
  }
  rc_status_t st = rc_propulsion_transition(r->truth_propulsion, &r->truth, &r->truth, cfg, demand);
  if (st != RC_OK) {
    return st;
  }
  *true_short = rc_propulsion_is_short(&scenario->propulsion, &r->truth, 0, cfg, demand);
  rc_monitor_params_t mp;
  rc_monitor_params_default(&mp);
  double reading[RC_STATE_DIM];
  rc_monitor_read(&mp, &r->truth, 0, truth_rng, reading);
  return rc_filter_step(r->filter, estimate, cfg, demand, reading, monitor_rng);
}

/* The mission update at the start of its step: the simulator's mission
 * changes, and reconfd is told with --policy daemon. */
static int apply_mission_update(const options_t *o, const rc_scenario_t *scenario,
                                rc_mission_t *mission, resources_t *r) {
  double speeds[RC_MAX_STEPS];
  memcpy(speeds, mission->speed_mps, sizeof speeds);
  memcpy(speeds + o->update_step - 1, o->update_speeds, o->update_count * sizeof(double));
  rc_mission_t updated;
  if (rc_mission_build(&updated, &scenario->vessel, &scenario->propulsion, speeds,
                       mission->steps) != RC_OK) {
    fprintf(stderr, "%s: --mission-update: the vessel model has no solution\n", prog);
    return APP_EXIT_USAGE;
  }
  *mission = updated;
  printf("mission update: from step %zu on, %zu new speeds\n", o->update_step, o->update_count);
  if (o->policy == POLICY_DAEMON) {
    char why[256];
    if (daemon_link_send_mission(r->link, r->mission_id, speeds, mission->steps,
                                 o->update_step - 1, why, sizeof why) != 0) {
      fprintf(stderr, "%s: warning: mission update: %s\n", prog, why);
    }
  }
  return 0;
}

/* What one mission came to. */
typedef struct {
  int success;          /* the true vehicle was never short (pf), or no step had risk */
  size_t first_short;   /* 1-based step the true vehicle first fell short, 0 = never */
  double summed_risk;
  double decision_s_mean;
} run_result_t;

static int run(const options_t *o, const rc_scenario_t *scenario, const rc_mission_t *planned,
               resources_t *r, run_result_t *res) {
  rc_mission_t live = *planned; /* the mission as known at each step */
  rc_mission_t *mission = &live;
  rc_particles_t estimate;
  rc_rng_t rng, truth_rng, monitor_rng;
  rc_rng_seed(&rng, o->seed);
  rc_rng_seed(&truth_rng, o->seed ^ TRUTH_STREAM);
  rc_rng_seed(&monitor_rng, o->seed ^ MONITOR_STREAM);
  /* The planner draws from a stream of its own, seeded like reconfd's
   * (--seed), so --policy mctsup and a reconfd started with the same seed
   * make the same decisions. */
  rc_rng_t plan_rng;
  rc_rng_seed(&plan_rng, o->seed);
  rc_status_t st = rc_particles_init(&estimate, o->particles, r->particle_mem,
                                     rc_particles_bytes(o->particles));
  st = st ? st
          : rc_particles_sample_prior(&estimate, o->particles, scenario->initial_state,
                                      &scenario->priors, &rng);
  if (st == RC_OK && o->monitor == MONITOR_PF) {
    st = rc_particles_sample_prior(&r->truth, 1, scenario->initial_state, &scenario->priors,
                                   &truth_rng);
    st = st ? st : rc_filter_start(r->filter, &estimate);
  }
  if (st != RC_OK) {
    fprintf(stderr, "%s: sampling the initial particle set: %s\n", prog, rc_strerror(st));
    return APP_EXIT_FAILURE;
  }
  const int table = !o->quiet;
  if (table) {
    printf("reconf-sim: %zu steps, %zu particles, seed %llu, policy %s, monitor %s\n",
           mission->steps, o->particles, (unsigned long long)o->seed, policy_names[o->policy],
           o->monitor == MONITOR_PF ? "pf" : "none");
    print_header();
  }
  if (r->csv && table) {
    csv_header(r->csv);
  }
  double summed_risk = 0.0, last_risk = 0.0, decision_total_s = 0.0;
  size_t short_steps = 0, first_short = 0;
  rc_configuration_t previous = rc_configuration_standard();
  for (size_t t = 0; t < mission->steps; t++) {
    rc_configuration_t cfg;
    double decision_s;
    if (o->update_step == t + 1) {
      int rc = apply_mission_update(o, scenario, mission, r);
      if (rc != 0) {
        return rc;
      }
    }
    st = choose(o, r, &estimate, mission, t, previous, &plan_rng, &cfg, &decision_s);
    if (st != RC_OK) {
      fprintf(stderr, "%s: step %zu: %s failed: %s\n", prog, t + 1, policy_names[o->policy],
              rc_strerror(st));
      return APP_EXIT_FAILURE;
    }
    int true_short;
    st = advance(o, scenario, mission, r, &estimate, t, cfg, &truth_rng, &monitor_rng,
                 &true_short);
    if (st != RC_OK) {
      fprintf(stderr, "%s: step %zu: transition failed: %s\n", prog, t + 1, rc_strerror(st));
      return APP_EXIT_FAILURE;
    }
    if (true_short > 0) {
      first_short = short_steps++ ? first_short : t + 1;
    }
    last_risk = rc_propulsion_risk(&scenario->propulsion, &estimate, cfg, &mission->demand[t]);
    summed_risk += last_risk;
    decision_total_s += decision_s;
    previous = cfg;
    if (table) {
      quartiles_t q;
      compute_quartiles(&estimate, r->scratch, &q);
      print_row(t, mission, cfg, last_risk, &q, decision_s, true_short);
      if (r->csv) {
        csv_row(r->csv, t, mission, cfg, last_risk, &q, decision_s);
      }
    }
  }
  *res = (run_result_t){
      .success = o->monitor == MONITOR_PF ? short_steps == 0 : summed_risk == 0.0,
      .first_short = short_steps ? first_short : 0,
      .summed_risk = summed_risk,
      .decision_s_mean = decision_total_s / (double)mission->steps,
  };
  if (!table) {
    return 0;
  }
  printf("summary: summed risk %.4f, last-step risk %.4f over %zu steps, decisions %.3f s\n",
         summed_risk, last_risk, mission->steps, decision_total_s);
  if (o->monitor == MONITOR_PF) {
    if (short_steps) {
      printf("true vehicle: short on %zu step%s, first on step %zu\n", short_steps,
             short_steps == 1 ? "" : "s", first_short);
    } else {
      printf("true vehicle: never short, mission accomplished\n");
    }
  }
  return 0;
}

/* Wilson score interval for k successes in n trials, 95%. */
static void wilson(size_t k, size_t n, double *lo, double *hi) {
  const double z = 1.959963984540054;
  const double p = (double)k / (double)n, z2n = z * z / (double)n;
  const double centre = (p + z2n / 2.0) / (1.0 + z2n);
  const double half = z * sqrt(p * (1.0 - p) / (double)n + z2n / (4.0 * (double)n)) / (1.0 + z2n);
  *lo = centre - half;
  *hi = centre + half;
}

/* --runs: every run of this shard for every policy, one CSV row each, a
 * summary per policy, and progress on stderr. */
static int evaluate(const options_t *o, const rc_scenario_t *scenario, const rc_mission_t *mission,
                    resources_t *r) {
  fprintf(r->csv, "run,seed,policy,success,first_short_step,summed_risk,decision_s_mean\n");
  size_t successes[POLICY_COUNT] = {0}, count[POLICY_COUNT] = {0};
  double risk_sum[POLICY_COUNT] = {0}, decision_sum[POLICY_COUNT] = {0};
  const uint64_t mine = (o->runs + o->shard_count - o->shard_index) / o->shard_count;
  const double start = app_monotonic_s();
  uint64_t done = 0;
  for (uint64_t k = o->shard_index - 1; k < o->runs; k += o->shard_count) {
    for (size_t p = 0; p < o->policy_count; p++) {
      options_t ro = *o;
      ro.seed = o->seed + k;
      ro.policy = o->policies[p];
      ro.quiet = 1;
      run_result_t res;
      int rc = run(&ro, scenario, mission, r, &res);
      if (rc != 0) {
        return rc;
      }
      fprintf(r->csv, "%llu,%llu,%s,%d,", (unsigned long long)k + 1,
              (unsigned long long)ro.seed, policy_names[ro.policy], res.success);
      if (res.first_short) {
        fprintf(r->csv, "%zu", res.first_short);
      }
      fprintf(r->csv, ",%.6g,%.6g\n", res.summed_risk, res.decision_s_mean);
      successes[p] += (size_t)res.success;
      count[p]++;
      risk_sum[p] += res.summed_risk;
      decision_sum[p] += res.decision_s_mean;
    }
    done++;
    const double elapsed = app_monotonic_s() - start;
    if (done == mine || done % (mine < 20 ? 1 : mine / 20) == 0) {
      fprintf(stderr, "%s: %llu/%llu runs, %.2f runs/s, about %.0f s left\n", prog,
              (unsigned long long)done, (unsigned long long)mine, (double)done / elapsed,
              elapsed / (double)done * (double)(mine - done));
    }
  }
  printf("reconf-sim evaluation: %llu runs (shard %llu/%llu), seeds from %llu, %zu particles, "
         "monitor %s\n",
         (unsigned long long)mine, (unsigned long long)o->shard_index,
         (unsigned long long)o->shard_count, (unsigned long long)o->seed, o->particles,
         o->monitor == MONITOR_PF ? "pf" : "none");
  printf("%-10s %6s %9s %17s %13s %16s\n", "policy", "runs", "success", "95% interval",
         "mean_risk", "mean_decision_s");
  for (size_t p = 0; p < o->policy_count; p++) {
    double lo, hi;
    wilson(successes[p], count[p], &lo, &hi);
    printf("%-10s %6zu %9.3f   [%.3f, %.3f] %13.4f %16.4f\n", policy_names[o->policies[p]],
           count[p], (double)successes[p] / (double)count[p], lo, hi,
           risk_sum[p] / (double)count[p], decision_sum[p] / (double)count[p]);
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
  if (o.update_step && (o.update_step > mission.steps ||
                        o.update_count != mission.steps - o.update_step + 1)) {
    fprintf(stderr,
            "%s: --mission-update '%s': step %zu of a %zu-step mission needs %zu speeds, "
            "got %zu\n",
            prog, o.mission_update, o.update_step, mission.steps,
            o.update_step <= mission.steps ? mission.steps - o.update_step + 1 : 0,
            o.update_count);
    return APP_EXIT_USAGE;
  }
  resources_t r = {0};
  rc = reserve(&o, &scenario, &r);
  if (rc != 0) {
    release(&r);
    return rc;
  }
  if (o.csv_path && (r.csv = fopen(o.csv_path, "w")) == NULL) {
    fprintf(stderr, "%s: --csv '%s': cannot open for writing: %s\n", prog, o.csv_path,
            strerror(errno));
    release(&r);
    return APP_EXIT_USAGE;
  }
  if (o.runs) {
    rc = evaluate(&o, &scenario, &mission, &r);
  } else {
    run_result_t res;
    rc = run(&o, &scenario, &mission, &r, &res);
  }
  int release_rc = release(&r);
  return rc ? rc : release_rc;
}
