/* reconf-sim: closed-loop mission simulator. Each step it asks a policy for
 * a configuration of the scenario's system, applies it, advances the
 * vehicle and reports the risk. */
#define _POSIX_C_SOURCE 200809L /* strtok_r, nanosleep */

#include <assert.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "app_advice.h"
#include "app_common.h"
#include "app_options.h"
#include "daemon_link.h"
#include "reconf/kinds_builtin.h"
#include "reconf/reconf.h"

static const char *prog = "reconf-sim";

/* The library's rc_sim_policy_t and rc_sim_monitor_t, in their order (checked
 * in main), and the daemon. */
typedef enum { POLICY_STANDARD, POLICY_GREEDY, POLICY_MCTSUP, POLICY_DAEMON } policy_t;
static const char *const policy_names[] = {"standard", "greedy", "mctsup", "daemon", NULL};
#define POLICY_COUNT 4
typedef enum { MONITOR_PF, MONITOR_NONE } monitor_t;
static const char *const monitor_names[] = {"pf", "none", NULL};
/* In the order of rc_particle_set_t (checked in main). */
static const char *const particle_set_names[] = {"random", "sobol", NULL};
/* In the order of rc_rollout_policy_t and rc_integrator_kind_t (checked in
 * main; the objectives' names are app_objective_names). */
static const char *const rollout_names[] = {"uniform", "feasible", "standard", "balanced", NULL};
static const char *const integrator_names[] = {"cvode", "rk4", NULL};
/* --leak-integrator: "default" leaves every boost_leak unit's as the
 * library sets it; the others are rc_leak_integrator_t + 1. */
static const char *const leak_integrator_names[] = {"default", "cvode", "dp54", NULL};

typedef struct {
  app_shared_options_t shared; /* first: --scenario, --seed, --memory-mib */
  const char *csv_path;
  int dump_scenario;
  int kind_keys;
  policy_t policy;
  int monitor;                 /* monitor_t */
  size_t particles;
  int particle_set;            /* rc_particle_set_t */
  rc_planner_config_t planner;
  int rollout;                 /* rc_rollout_policy_t */
  int objective;               /* rc_objective_t */
  int rollout_integrator;      /* rc_integrator_kind_t */
  int leak_integrator;         /* leak_integrator_names */
  unsigned rk4_substeps;
  unsigned threads;            /* root-parallel searches of the planner */
  int demand_model;            /* rc_demand_model_t */
  const char *lcm_url;
  double daemon_timeout_ms;
  double pace_ms;              /* --pace-ms: a pause before each step's estimate */
  policy_t policies[POLICY_COUNT]; /* --policy a,b,...: the evaluation's policies */
  size_t policy_count;
  uint64_t runs;               /* --runs N: a Monte Carlo evaluation; 0 = one mission */
  uint64_t shard_index;        /* --shard K/M: runs with index % M == K - 1 */
  uint64_t shard_count;
  int quiet;                   /* no per-step table (evaluations) */
  const char *mission_update;  /* STEP:SPEEDS, checked against the scenario in main */
  size_t update_step;          /* 1-based; 0 = no update */
  size_t update_count;
  double update_speeds[RC_MAX_STEPS];
  size_t explain_step;         /* --explain STEP (1-based); 0 = none */
  rc_advice_config_t advice;   /* --min-success (0 = off), --max-added-steps; max_loss_m
                                  from --max-distance-loss once the mission is known */
  int loss_fraction;           /* --max-distance-loss: 1 a fraction, 0 metres */
  double loss_value;
  int accept_advice;           /* the mission follows the advised profile from then on */
} options_t;

/* "a,b,c": known, distinct policy names. */
static int parse_policies(const char *text, void *options, char *why, size_t why_size) {
  options_t *o = options;
  char buf[128];
  if (strlen(text) >= sizeof buf || app_list_has_empty_entry(text)) {
    snprintf(why, why_size, "%s", strlen(text) >= sizeof buf ? "too long" : "empty entry in the list");
    return -1;
  }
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
      o->policy_count = 0;
      break;
    }
    o->policies[o->policy_count++] = (policy_t)found;
  }
  if (o->policy_count == 0) {
    snprintf(why, why_size,
             "unknown policy, or one named twice (known: standard, greedy, mctsup, daemon; a "
             "comma-separated list with --runs)");
    return -1;
  }
  o->policy = o->policies[0];
  return 0;
}

/* "K/M" with 1 <= K <= M. */
static int parse_shard(const char *text, void *options, char *why, size_t why_size) {
  options_t *o = options;
  char buf[64];
  snprintf(buf, sizeof buf, "%s", text);
  char *slash = strchr(buf, '/');
  const char *reason;
  if (slash != NULL) {
    *slash = '\0';
  }
  if (slash == NULL || app_parse_u64(buf, 1, 1000000, &o->shard_index, &reason) != 0 ||
      app_parse_u64(slash + 1, 1, 1000000, &o->shard_count, &reason) != 0 ||
      o->shard_index > o->shard_count) {
    snprintf(why, why_size, "expected K/M with 1 <= K <= M");
    return -1;
  }
  return 0;
}

/* "STEP:S1,S2,...": the step and the speeds, each checked; the count is
 * checked against the mission once the scenario is known. */
static int parse_mission_update(const char *text, void *options, char *why, size_t why_size) {
  options_t *o = options;
  char buf[2048];
  const char *reason = NULL;
  if (strlen(text) >= sizeof buf) {
    snprintf(why, why_size, "too long");
    return -1;
  }
  snprintf(buf, sizeof buf, "%s", text);
  char *colon = strchr(buf, ':');
  uint64_t step;
  if (colon == NULL) {
    snprintf(why, why_size, "expected STEP:SPEEDS, e.g. 10:6.1,6.1");
    return -1;
  }
  *colon = '\0';
  if (app_list_has_empty_entry(colon + 1)) {
    snprintf(why, why_size, "empty entry in the speed list (expected STEP:S1,S2,...)");
    return -1;
  }
  if (app_parse_u64(buf, 1, RC_MAX_STEPS, &step, &reason) != 0) {
    snprintf(why, why_size, "step: %s", reason);
    return -1;
  }
  o->update_count = 0;
  for (char *save = NULL, *tok = strtok_r(colon + 1, ",", &save); tok;
       tok = strtok_r(NULL, ",", &save)) {
    if (o->update_count == RC_MAX_STEPS) {
      snprintf(why, why_size, "more speeds than the longest mission");
      return -1;
    }
    /* the scenario says later whether these are speeds or demands */
    if (app_parse_double(tok, 0.0, RC_MAX_DEMAND, &o->update_speeds[o->update_count++],
                         &reason) != 0) {
      snprintf(why, why_size, "speed '%s': %s", tok, reason);
      return -1;
    }
  }
  if (o->update_count == 0) {
    snprintf(why, why_size, "no speeds");
    return -1;
  }
  o->update_step = (size_t)step;
  o->mission_update = text;
  return 0;
}

/* --max-distance-loss: a fraction of the mission's distance or metres. */
static int parse_loss(const char *text, void *options, char *why, size_t why_size) {
  options_t *o = options;
  const char *reason = NULL;
  if (app_advice_parse_loss(text, &o->loss_fraction, &o->loss_value, &reason) != 0) {
    snprintf(why, why_size, "%s (a fraction 0..1 of the mission's distance, or metres: 20000m)",
             reason);
    return -1;
  }
  return 0;
}

#define OPT(field) offsetof(options_t, field)

/* Every option of reconf-sim, its default and its help. Planner settings
 * without a default here take the library's (rc_planner_config_default). */
static const app_option_t option_table[] = {
    APP_OPTION_SCENARIO,
    {.name = "dump-scenario", .kind = APP_OPT_FLAG, .offset = OPT(dump_scenario),
     .help = "print the effective scenario as a scenario file and exit"},
    {.name = "kind-keys", .kind = APP_OPT_FLAG, .offset = OPT(kind_keys),
     .help = "print every built-in kind's key table (Markdown, as docs/scenario.md has it)\n"
             "and exit"},
    {.name = "policy", .metavar = "NAME", .kind = APP_OPT_CUSTOM, .parse = parse_policies,
     .def = "standard",
     .help = "standard: the configuration running every unit (when allowed);\n"
             "greedy: least step risk, then least added degradation;\n"
             "mctsup: plan every step with the MCTSUP planner;\n"
             "daemon: ask reconfd over LCM each step"},
    {.name = "monitor", .metavar = "NAME", .kind = APP_OPT_CHOICE, .offset = OPT(monitor),
     .choices = monitor_names, .def = "pf",
     .help = "pf: a true vehicle drawn from the priors degrades under the\n"
             "applied configuration, is read with noise, and a particle\n"
             "filter's particles are the estimate (docs/monitor.md);\n"
             "none: the next estimate is the current particle set\n"
             "propagated under the applied configuration"},
    {.name = "particles", .metavar = "N", .kind = APP_OPT_SIZE, .offset = OPT(particles),
     .umin = 1, .umax = RC_MAX_PARTICLES, .def = "100",
     .help = "particles in the estimate, %R"},
    {.name = "particle-set", .metavar = "NAME", .kind = APP_OPT_CHOICE,
     .offset = OPT(particle_set), .choices = particle_set_names, .def = "sobol", /* RC_DEFAULT_PARTICLE_SET, checked */
     .help = "how the prior estimate is drawn: random: independent draws;\n"
             "sobol: scrambled Sobol points through the priors' quantiles\n"
             "(docs/propagation.md); the true vehicle is always random"},
    APP_OPTION_SEED,
    {.name = "csv", .metavar = "FILE", .kind = APP_OPT_STRING, .offset = OPT(csv_path),
     .help = "also write one CSV row per step to FILE"},
    APP_OPT_HEADING("evaluation (docs/results.md)"),
    {.name = "runs", .metavar = "N", .kind = APP_OPT_U64, .offset = OPT(runs), .umin = 1,
     .umax = 1000000,
     .help = "N closed-loop missions, seeds S..S+N-1, each with its own\n"
             "true vehicle, for every policy of --policy a,b,...; --csv\n"
             "then gets one row per run and policy   [none: one mission]"},
    {.name = "shard", .metavar = "K/M", .kind = APP_OPT_CUSTOM, .parse = parse_shard,
     .help = "only the runs whose index modulo M is K-1 (merge the CSVs\n"
             "with tools/merge_eval)   [1/1]"},
    {.name = "mission-update", .metavar = "STEP:SPEEDS", .kind = APP_OPT_CUSTOM,
     .parse = parse_mission_update,
     .help = "from step STEP (1-based) on, the mission's speeds\n"
             "become SPEEDS (m/s, comma-separated, one per step to the\n"
             "end); sent to reconfd with --policy daemon"},
    APP_OPT_HEADING("planner (mctsup; docs/planner.md)"),
    {.name = "explain", .metavar = "STEP", .kind = APP_OPT_SIZE, .offset = OPT(explain_step),
     .umin = 1, .umax = RC_MAX_STEPS,
     .help = "with --policy mctsup: after the mission, the root's\n"
             "alternatives at step STEP's decision (1-based): every\n"
             "allowed configuration with its visits, search value and\n"
             "the exact summed risk of its best continuation\n"
             "(docs/planner.md, \"Explaining a decision\")   [none]"},
    {.name = "iterations", .metavar = "N", .kind = APP_OPT_U64, .offset = OPT(planner.iterations),
     .umin = 0, .umax = UINT32_MAX, .help = "iterations per decision, 0 = deadline only"},
    {.name = "deadline-ms", .metavar = "MS", .kind = APP_OPT_DOUBLE,
     .offset = OPT(planner.deadline_ms), .dmin = 0.0, .dmax = 1e9,
     .help = "wall-clock budget per decision (reconfd's default; --policy\n"
             "daemon: reconfd's own), 0 = none; when it passes before any\n"
             "answer, the step falls back (status deadline)"},
    {.name = "rollout", .metavar = "NAME", .kind = APP_OPT_CHOICE, .offset = OPT(rollout),
     .choices = rollout_names, .help = "how rollouts choose: %C"},
    {.name = "rollout-particles", .metavar = "N", .kind = APP_OPT_SIZE,
     .offset = OPT(planner.rollout_particles), .umin = 1, .umax = RC_MAX_PARTICLES,
     .help = "particles in rollouts   [20, or --particles if fewer]"},
    {.name = "exploration", .metavar = "C", .kind = APP_OPT_DOUBLE,
     .offset = OPT(planner.exploration), .dmin = 0.0, .dmax = 1e6,
     .help = "UCT constant relative to the return range"},
    {.name = "exact-margin", .metavar = "X", .kind = APP_OPT_DOUBLE,
     .offset = OPT(planner.exact_margin), .dmin = 0.0, .dmax = 1e6,
     .help = "with --rollout-particles below --particles: replay a\n"
             "sequence on all particles when its estimate is within X\n"
             "of the best exact return"},
    {.name = "objective", .metavar = "NAME", .kind = APP_OPT_CHOICE, .offset = OPT(objective),
     .choices = app_objective_names, .help = "what the search maximises: %C"},
    {.name = "change-penalty", .metavar = "X", .kind = APP_OPT_DOUBLE,
     .offset = OPT(planner.change_penalty), .dmin = 0.0, .dmax = 1e6,
     .help = "reward penalty per configuration change"},
    {.name = "improve-kicks", .metavar = "N", .kind = APP_OPT_UNSIGNED,
     .offset = OPT(planner.improve_kicks), .umin = 0, .umax = RC_MAX_IMPROVE_KICKS,
     .help = "restarts of the local search from the best plan with a\n"
             "random window changed   [100000]"},
    {.name = "improve-kick-share", .metavar = "S", .kind = APP_OPT_DOUBLE,
     .offset = OPT(planner.improve_kick_share), .dmin = 0.0, .dmax = RC_MAX_IMPROVE_KICK_SHARE,
     .help = "the restarts stop before their work passes S times the\n"
             "work before them (counted, not timed); 0 = no bound; with\n"
             "--iterations 0 the deadline bounds them instead   [0.25]"},
    {.name = "improve-min-kicks", .metavar = "N", .kind = APP_OPT_UNSIGNED,
     .offset = OPT(planner.improve_min_kicks), .umin = 0, .umax = RC_MAX_IMPROVE_KICKS,
     .help = "the first N restarts may spend up to the work before\n"
             "them; the share bounds those after them   [8]"},
    {.name = "stall-iterations", .metavar = "N", .kind = APP_OPT_U64,
     .offset = OPT(planner.stall_iterations), .umin = 0, .umax = UINT32_MAX,
     .help = "the tree search also ends after N iterations in a row\n"
             "without a better plan; 0 = never   [500]"},
    {.name = "exact-sequences", .metavar = "N", .kind = APP_OPT_U64,
     .offset = OPT(planner.exact_sequences), .umin = 0, .umax = RC_MAX_EXACT_SEQUENCES,
     .help = "remaining steps of at most N sequences are solved exactly\n"
             "(every sequence, no tree search); 0 = never   [4096]"},
    APP_OPTION_DEMAND_MODEL(OPT(demand_model)),
    APP_OPTION_MEMORY_MIB,
    {.name = "rollout-integrator", .metavar = "NAME", .kind = APP_OPT_CHOICE,
     .offset = OPT(rollout_integrator), .choices = integrator_names, .def = "cvode",
     .help = "leak ODE in rollouts: %C"},
    {.name = "leak-integrator", .metavar = "NAME", .kind = APP_OPT_CHOICE,
     .offset = OPT(leak_integrator), .choices = leak_integrator_names, .def = "default",
     .help = "the leak ODE's integrator everywhere it is exact (the tree,\n"
             "the rollouts' CVODE and the replay): %C\n"
             "(default: the library's, docs/performance.md)"},
    {.name = "rk4-substeps", .metavar = "N", .kind = APP_OPT_UNSIGNED, .offset = OPT(rk4_substeps),
     .umin = 1, .umax = 1000, .def = "4", .help = "RK4 steps per mission step, %R"},
    {.name = "threads", .metavar = "T", .kind = APP_OPT_UNSIGNED, .offset = OPT(threads),
     .umin = 1, .umax = RC_MAX_THREADS, .def = "1",
     .help = "root-parallel searches, %R, each with 1/T of the\n"
             "iterations and of the arena"},
    APP_OPT_HEADING("mission advice (mctsup; docs/advice.md)"),
    {.name = "min-success", .metavar = "P", .kind = APP_OPT_DOUBLE,
     .offset = OPT(advice.min_success), .dmin = 0.0, .dmax = 1.0,
     .help = "when the plan's success is below P, seek the least lowering\n"
             "of the remaining speeds that reaches it   [0: off]"},
    {.name = "max-distance-loss", .metavar = "X", .kind = APP_OPT_CUSTOM, .parse = parse_loss,
     .def = "0.1",
     .help = "distance the advice may give up over the mission: a\n"
             "fraction of the mission's distance, or metres (20000m)"},
    {.name = "max-added-steps", .metavar = "N", .kind = APP_OPT_UNSIGNED,
     .offset = OPT(advice.max_added_steps), .umin = 0, .umax = RC_MAX_STEPS, .def = "0",
     .help = "an arrival delay: up to N steps appended to sail the\n"
             "distance given up, %R; 0 = the distance is given up"},
    {.name = "accept-advice", .kind = APP_OPT_FLAG, .offset = OPT(accept_advice),
     .help = "the mission follows the advised speeds from the step of\n"
             "each advice on (and its plan's configuration that step)"},
    APP_OPT_HEADING("daemon (reconfd with its default channels; docs/deployment.md)"),
    {.name = "lcm-url", .metavar = "URL", .kind = APP_OPT_STRING, .offset = OPT(lcm_url),
     .def = "udpm://239.255.76.67:7667?ttl=0", .help = "LCM provider"},
    {.name = "daemon-timeout-ms", .metavar = "MS", .kind = APP_OPT_DOUBLE,
     .offset = OPT(daemon_timeout_ms), .dmin = 1.0, .dmax = 1e9, .def = "60000",
     .help = "wait for each answer while reconfd's heartbeat says it\n"
             "plans, and MS past its last such word (at most 30 min),\n"
             "then fall back to the standard configuration with a\n"
             "warning (status daemon: ...)"},
    {.name = "pace-ms", .metavar = "MS", .kind = APP_OPT_DOUBLE, .offset = OPT(pace_ms),
     .dmin = 0.0, .dmax = 60000.0, .def = "0",
     .help = "wait MS before sending each step's estimate, %R, so that\n"
             "a person (or the live page's test) can follow the mission"},
};

static const app_options_spec_t options_spec = {
    .prog = "reconf-sim",
    .synopsis = "[options]",
    .description = "Closed-loop simulation of a mission under a reconfiguration policy.",
    .epilogue = "Per step, the table and --csv give step, speed_mps, power_kw (a demand\n"
                "mission: demand, stage0), configuration, risk, the quartiles of every\n"
                "unit's state (E1_leak_area_m2_q25, ...), decision_s and status (planned,\n"
                "or why a fallback was taken).\n"
                "Exit status: 0 done, 1 failure while running, 2 bad input.",
    .table = option_table,
    .count = sizeof option_table / sizeof option_table[0],
    .options_size = sizeof(options_t),
};

/* Returns -1 to go on, or an exit status. */
static int parse_args(int argc, char **argv, options_t *o) {
  memset(o, 0, sizeof *o);
  o->shard_index = o->shard_count = 1;
  rc_planner_config_default(&o->planner, 100);
  /* the apps' default deadline (reconfd's), not the library's none: a
   * simulated mission decides as the vehicle would */
  o->planner.deadline_ms = RC_DEFAULT_DEADLINE_MS;
  rc_advice_config_default(&o->advice);
  o->rollout = (int)o->planner.rollout;
  o->objective = (int)o->planner.objective;
  unsigned char given[sizeof option_table / sizeof option_table[0]];
  int rc = app_options_parse(&options_spec, o, argc, argv, given);
  if (rc >= 0) {
    return rc;
  }
  if (o->policy_count > 1 && o->runs == 0) {
    return app_options_fail(&options_spec, "several policies need --runs N");
  }
  for (size_t k = 0; o->runs && k < o->policy_count; k++) {
    if (o->policies[k] == POLICY_DAEMON) {
      return app_options_fail(&options_spec, "--runs evaluates in-process policies, not daemon");
    }
  }
  if (o->explain_step && (o->policy != POLICY_MCTSUP || o->runs)) {
    return app_options_fail(&options_spec, "--explain needs --policy mctsup and one mission");
  }
  o->planner.explain = o->explain_step > 0;
  int plans = 0;
  for (size_t k = 0; k < o->policy_count; k++) {
    plans = plans || o->policies[k] == POLICY_MCTSUP || o->policies[k] == POLICY_DAEMON;
  }
  if (o->advice.min_success > 0.0 && (!plans || o->policy == POLICY_DAEMON)) {
    return app_options_fail(&options_spec, "--min-success needs --policy mctsup (reconfd has "
                                           "its own min_success)");
  }
  if (o->accept_advice && !(o->advice.min_success > 0.0) && o->policy != POLICY_DAEMON) {
    return app_options_fail(&options_spec, "--accept-advice needs --min-success P > 0 (or "
                                           "--policy daemon)");
  }
  if (o->runs && o->csv_path == NULL) {
    return app_options_fail(&options_spec, "--runs needs --csv FILE for the per-run results");
  }
  if (o->planner.iterations == 0 && !(o->planner.deadline_ms > 0.0)) {
    /* without either budget a plan would never end (reconfd says the same) */
    return app_options_fail(&options_spec, "--iterations 0 needs a --deadline-ms above 0");
  }
  o->planner.particles = o->particles;
  o->planner.rollout = (rc_rollout_policy_t)o->rollout;
  o->planner.objective = (rc_objective_t)o->objective;
  const size_t rollout_entry =
      (size_t)(app_options_find(&options_spec, "rollout-particles") - option_table);
  if (!given[rollout_entry]) { /* the library's default for this particle count */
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

/* ---- Output: one row per step ---- */

typedef struct {
  size_t step; /* 0-based */
  double speed_mps, power_kw;
  int configuration; /* -1: none */
  double risk;
  double q[RC_MAX_UNITS][3]; /* quartiles of each unit's state */
  double decision_s;
  int true_short; /* 1 or 0 for the true vehicle, -1 when there is none */
  char status[320]; /* "daemon: status N: " and the daemon's reason */
} step_row_t;

/* Column names, from the system. The table shows the CSV's columns with a
 * two-line header: each unit's state over its three quartile columns, then
 * the column names with the quartiles as q25, q50, q75. */
typedef struct {
  const rc_system_t *sys;
  char state_name[RC_MAX_UNITS][RC_NAME_MAX + 16]; /* "E1_leak_area_m2" */
  int configuration_width;
  /* The step's value and stage 0's demand: speed_mps and power_kw for a
   * vessel's mission, demand and stage0 for a demand mission. */
  const char *value_label, *demand_label;
} columns_t;

static const char *const quartile_suffix[3] = {"q25", "q50", "q75"};
#define QUARTILE_WIDTH 9 /* "%.3e" */
#define UNIT_SPAN (3 * QUARTILE_WIDTH + 2)

static void columns_init(columns_t *c, const rc_system_t *sys, rc_mission_form_t form) {
  c->sys = sys;
  c->value_label = form == RC_MISSION_DEMANDS ? "demand" : "speed_mps";
  c->demand_label = form == RC_MISSION_DEMANDS ? "stage0" : "power_kw";
  c->configuration_width = (int)strlen("configuration");
  for (size_t i = 0; i < sys->configurations; i++) {
    char name[RC_CONFIGURATION_NAME_MAX];
    rc_system_configuration_name(sys, i, name, sizeof name);
    int len = (int)strlen(name);
    c->configuration_width = len > c->configuration_width ? len : c->configuration_width;
  }
  for (size_t u = 0; u < sys->units; u++) {
    snprintf(c->state_name[u], sizeof c->state_name[u], "%s_%s", sys->unit[u].name,
             app_unit_state_name(sys, u));
  }
}

static void compute_quartiles(const rc_system_t *sys, const rc_particles_t *set, double *scratch,
                              step_row_t *row) {
  static const double levels[3] = {0.25, 0.5, 0.75};
  for (size_t u = 0; u < sys->units; u++) {
    for (int k = 0; k < 3; k++) {
      row->q[u][k] = rc_particles_state_quantile(set, sys->unit[u].state_dim, levels[k], scratch);
    }
  }
}

static void print_header(const columns_t *c) {
  const int fixed = 4 + 1 + 9 + 1 + 9 + 1 + c->configuration_width + 1 + 6;
  int column = 0;
  printf("%*s", fixed, "");
  for (size_t u = 0; u < c->sys->units; u++) {
    /* each name centred over its unit's columns, no trailing blanks */
    const int len = (int)strlen(c->state_name[u]);
    const int start = (int)u * (UNIT_SPAN + 1) + 1 + (len < UNIT_SPAN ? (UNIT_SPAN - len) / 2 : 0);
    const int pad = start > column ? start - column : (u ? 1 : 0);
    printf("%*s%s", pad, "", c->state_name[u]);
    column += pad + len;
  }
  printf("\n%4s %9s %9s %-*s %6s", "step", c->value_label, c->demand_label,
         c->configuration_width,
         "configuration", "risk");
  for (size_t u = 0; u < c->sys->units; u++) {
    for (int k = 0; k < 3; k++) {
      printf(" %*s", QUARTILE_WIDTH, quartile_suffix[k]);
    }
  }
  printf(" %10s %5s %s\n", "decision_s", "short", "status");
}

static void print_row(const columns_t *c, const step_row_t *row) {
  char name[RC_CONFIGURATION_NAME_MAX];
  printf("%4zu %9.2f %9.2f %-*s %6.3f", row->step + 1, row->speed_mps, row->power_kw,
         c->configuration_width,
         app_configuration_name(c->sys, row->configuration, name, sizeof name), row->risk);
  for (size_t u = 0; u < c->sys->units; u++) {
    for (int k = 0; k < 3; k++) {
      printf(" %*.3e", QUARTILE_WIDTH, row->q[u][k]);
    }
  }
  printf(" %10.4f %5s %s\n", row->decision_s,
         row->true_short < 0 ? "-" : (row->true_short ? "YES" : "no"), row->status);
}

static void csv_header(FILE *f, const columns_t *c) {
  fprintf(f, "step,%s,%s,configuration,risk", c->value_label, c->demand_label);
  for (size_t u = 0; u < c->sys->units; u++) {
    for (int k = 0; k < 3; k++) {
      fprintf(f, ",%s_%s", c->state_name[u], quartile_suffix[k]);
    }
  }
  fprintf(f, ",decision_s,status\n");
}

/* A CSV field: quoted when it holds a comma, a quote or a line break. */
static void csv_text(FILE *f, const char *text) {
  if (strpbrk(text, ",\"\r\n") == NULL) {
    fputs(text, f);
    return;
  }
  fputc('"', f);
  for (const char *p = text; *p; p++) {
    if (*p == '"') {
      fputc('"', f);
    }
    fputc(*p == '\r' || *p == '\n' ? ' ' : *p, f);
  }
  fputc('"', f);
}

static void csv_row(FILE *f, const columns_t *c, const step_row_t *row) {
  char name[RC_CONFIGURATION_NAME_MAX];
  fprintf(f, "%zu,%.6g,%.6g,%s,%.6g", row->step + 1, row->speed_mps, row->power_kw,
          app_configuration_name(c->sys, row->configuration, name, sizeof name), row->risk);
  for (size_t u = 0; u < c->sys->units; u++) {
    for (int k = 0; k < 3; k++) {
      fprintf(f, ",%.9g", row->q[u][k]);
    }
  }
  fprintf(f, ",%.6g,", row->decision_s);
  csv_text(f, row->status);
  fputc('\n', f);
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

/* Each built-in kind's key table, from its table (docs/scenario.md). */
/* --leak-integrator: every boost_leak unit's engine integrates its leak
 * with the one named (0, "default": as the library set it). */
static void set_leak_integrator(rc_system_t *sys, int choice) {
  for (size_t u = 0; choice > 0 && u < sys->units; u++) {
    if (rc_system_unit_kind(sys, u) == &rc_kind_boost_leak) {
      rc_boost_leak_t b = rc_boost_leak_get(&sys->unit[u].model);
      b.engine.integrator = (rc_leak_integrator_t)(choice - 1);
      rc_boost_leak_set(&sys->unit[u].model, &b);
    }
  }
}

static int print_kind_keys(void) {
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  for (size_t i = 0; i < kinds.count; i++) {
    const size_t need = rc_scenario_kind_keys_markdown(kinds.kind[i], NULL, 0);
    char *text = malloc(need + 1);
    if (text == NULL) {
      fprintf(stderr, "%s: out of memory\n", prog);
      return APP_EXIT_FAILURE;
    }
    rc_scenario_kind_keys_markdown(kinds.kind[i], text, need + 1);
    printf("%s#### Kind `%s`\n\n%s.\n\n%s", i ? "\n" : "", kinds.kind[i]->name,
           kinds.kind[i]->summary, text);
    free(text);
  }
  return 0;
}

/* ---- Resources ---- */

typedef struct {
  rc_sim_t *sim;         /* the estimate, the true vehicle and the filter */
  double *scratch;       /* quantiles */
  app_planner_t planner; /* only for --policy mctsup */
  daemon_link_t *link;   /* only for --policy daemon */
  double pace_ms;        /* --pace-ms */
  char mission_id[40];
  FILE *csv;
  /* --explain: the alternatives of that step's decision */
  rc_alternative_t *alternatives;
  size_t alternative_count;
  uint64_t explained_iterations;
  int explained; /* 1 once that step's plan succeeded */
  /* --min-success: the advisor, its last advice, and what the run's
   * accepted advice came to */
  rc_advisor_t *advisor;
  rc_advice_t *advice; /* also reconfd's, with --policy daemon --accept-advice */
  const rc_scenario_t *scenario;
  int previous;       /* the configuration applied the step before */
  double lowered_m;   /* accepted: distance lowered, given up, steps appended */
  double given_up_m;
  unsigned added_steps;
  unsigned advices;   /* steps on which advice was sought */
  double advice_s;    /* their summed time */
} resources_t;

/* Returns APP_EXIT_FAILURE when the CSV file could not be completed. */
static int release(resources_t *r) {
  app_planner_close(&r->planner);
  daemon_link_close(r->link);
  rc_sim_destroy(r->sim);
  free(r->scratch);
  free(r->alternatives);
  rc_advisor_destroy(r->advisor);
  free(r->advice);
  const int csv_bad = r->csv && ferror(r->csv);
  if (r->csv && (fclose(r->csv) != 0 || csv_bad)) {
    fprintf(stderr, "%s: error writing the CSV file: %s\n", prog, strerror(errno));
    return APP_EXIT_FAILURE;
  }
  return 0;
}

/* The daemon link, in one place (apps/daemon_link.h). */
static daemon_link_t *link_open(const options_t *o, const rc_system_t *sys, char *why,
                                size_t why_size) {
  return daemon_link_open(o->lcm_url, sys, o->daemon_timeout_ms, why, why_size);
}

/* Everything a run needs, reserved before the mission starts. */
static int reserve(const options_t *o, const rc_scenario_t *scenario, resources_t *r) {
  const rc_system_t *sys = &scenario->system;
  const size_t n = o->particles;
  rc_status_t st = RC_E_NO_MEMORY;
  r->scratch = malloc(n * sizeof(double));
  r->scenario = scenario;
  r->sim = rc_sim_create(sys, n, (rc_sim_monitor_t)o->monitor, NULL, &st);
  if (r->sim != NULL) {
    rc_sim_set_particle_set(r->sim, (rc_particle_set_t)o->particle_set);
    st = rc_sim_set_demand_model(r->sim, (rc_demand_model_t)o->demand_model);
    assert(st == RC_OK);
  }
  if (!r->scratch || !r->sim) {
    fprintf(stderr, "%s: cannot reserve memory for %zu particles and the monitor: %s\n", prog, n,
            rc_strerror(r->sim ? RC_E_NO_MEMORY : st));
    return APP_EXIT_FAILURE;
  }
  if (o->policy == POLICY_DAEMON && o->accept_advice &&
      (r->advice = malloc(sizeof *r->advice)) == NULL) {
    fprintf(stderr, "%s: cannot reserve memory for the advice\n", prog);
    return APP_EXIT_FAILURE;
  }
  if (o->policy == POLICY_DAEMON) {
    char why[256];
    snprintf(r->mission_id, sizeof r->mission_id, "reconf-sim-%llu",
             (unsigned long long)o->shared.seed);
    r->link = link_open(o, sys, why, sizeof why);
    r->pace_ms = o->pace_ms;
    double sd[RC_MAX_STEPS]; /* uncertain demand: reconfd gets the distribution */
    rc_scenario_speed_sd(scenario, scenario->speed_mps, scenario->steps, sd);
    if (r->link != NULL) {
      daemon_link_set_speed_sd(r->link, sd, scenario->steps);
      daemon_link_set_sea_states(r->link, scenario->sea_state_weight,
                                 scenario->sea_state_speed_factor, scenario->sea_states);
    }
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
  rc_advice_config_t advice = o->advice;
  advice.form = scenario->mission_form; /* its speeds are the mission's values */
  if (o->advice.min_success > 0.0 &&
      ((r->advice = malloc(sizeof *r->advice)) == NULL ||
       (r->advisor = rc_advisor_create(&advice, sys, &scenario->vessel, n, &st)) == NULL)) {
    fprintf(stderr, "%s: cannot create the advisor: %s\n", prog, rc_strerror(st));
    return APP_EXIT_FAILURE;
  }
  if (o->explain_step &&
      (r->alternatives = malloc(RC_MAX_CONFIGURATIONS * sizeof *r->alternatives)) == NULL) {
    fprintf(stderr, "%s: cannot reserve memory for --explain\n", prog);
    return APP_EXIT_FAILURE;
  }
  return app_planner_open(&r->planner, prog, scenario, &o->planner,
                          (rc_integrator_kind_t)o->rollout_integrator, o->rk4_substeps,
                          o->shared.memory_mib, o->threads);
}

/* ---- One step ---- */

/* --pace-ms: a pause that only slows the mission down for whoever watches
 * it; the decisions do not depend on it. */
static void pace(double ms) {
  struct timespec ts = {.tv_sec = (time_t)(ms / 1000.0),
                        .tv_nsec = (long)(fmod(ms, 1000.0) * 1e6)};
  while (ms > 0.0 && nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

/* reconfd's choice for step t over LCM, or the fallback with a warning; the
 * row's status says which. */
static void choose_daemon(const rc_system_t *sys, resources_t *r, const rc_mission_t *mission,
                          size_t t, step_row_t *row, rc_sim_decision_t *d) {
  char why[256] = "", name[RC_CONFIGURATION_NAME_MAX];
  int code = 0, c = -1;
  *d = (rc_sim_decision_t){.configuration = -1, .status = "planned"};
  pace(r->pace_ms);
  if (daemon_link_decide(r->link, r->mission_id, rc_sim_estimate(r->sim), t, &c, &code,
                         &d->decision_s, why, sizeof why) != 0) {
    /* the standard policy's choice: the fallback, kept to the constraints */
    rc_sim_decision_t fallback;
    c = rc_sim_decide(r->sim, RC_SIM_STANDARD, NULL, mission, t, &fallback) == RC_OK
            ? fallback.configuration
            : rc_system_fallback(sys, t);
    fprintf(stderr, "%s: warning: step %zu: %s; applying %s\n", prog, t + 1, why,
            app_configuration_name(sys, c, name, sizeof name));
    snprintf(row->status, sizeof row->status, "daemon: %s", why);
  } else if (code != 0) {
    fprintf(stderr, "%s: warning: step %zu: reconfd fell back (status %d%s%s)\n", prog, t + 1,
            code, why[0] ? ": " : "", why);
    snprintf(row->status, sizeof row->status, "daemon: status %d%s%s", code,
             why[0] ? ": " : "", why);
  }
  d->configuration = c;
}

/* What accepting advice `a` at step t does: the mission becomes its profile
 * and the step its plan's configuration. */
static rc_status_t accept_advice(resources_t *r, const rc_advice_t *a, rc_mission_t *mission,
                                 rc_sim_decision_t *d) {
  rc_mission_t advised;
  rc_status_t st = rc_mission_build_form(&advised, r->scenario->mission_form,
                                         &r->scenario->vessel, &r->scenario->system,
                                         a->speed_mps, a->steps);
  if (st != RC_OK) {
    return st;
  }
  *mission = advised;
  d->configuration = a->plan.chosen;
  r->lowered_m += a->lowered_m;
  r->given_up_m += a->given_up_m;
  r->added_steps += a->added_steps;
  return RC_OK;
}

/* Seeds the advice's planner stream: the run's seed with this, plus the
 * step, so that seeking advice leaves the policy's own draws alone. */
#define ADVICE_STREAM 0x6164766963652121ULL /* "advice!!" */

/* --min-success: advice on the planner's plan of step t; accepted
 * (--accept-advice) when it lowers something, the mission and the step's
 * configuration become the advice's. */
static rc_status_t advise(const options_t *o, resources_t *r, rc_mission_t *mission, size_t t,
                          rc_sim_decision_t *d) {
  const rc_advice_request_t req = {
      .root = rc_sim_estimate(r->sim), .mission = mission, .step = t, .previous = r->previous,
      .plan = rc_sim_plan(r->sim), .seed = (o->shared.seed ^ ADVICE_STREAM) + t,
      .given_up_m = r->lowered_m, .added_steps = r->added_steps,
      .history = rc_sim_history(r->sim)};
  rc_advice_t *a = r->advice;
  rc_status_t st = rc_advice_seek(r->advisor, r->planner.planner, &req, a);
  if (st != RC_OK) {
    fprintf(stderr, "%s: step %zu: advice failed: %s\n", prog, t + 1, rc_strerror(st));
    return st;
  }
  if (!a->sought) {
    return RC_OK;
  }
  r->advices++;
  r->advice_s += a->seconds;
  const int accept = o->accept_advice && a->lowered_m > 0.0;
  if (accept) {
    st = accept_advice(r, a, mission, d);
  }
  if (!o->quiet) {
    app_advice_print(stdout, a, accept, r->scenario->mission_form);
  }
  return st;
}

/* --policy daemon --accept-advice: reconfd's advice on the step's decision,
 * printed and applied (reconfd is told the new speeds as a mission update;
 * an update keeps the step count, so advice with appended steps is only
 * printed). */
static void daemon_advice(resources_t *r, rc_mission_t *mission, size_t t, rc_sim_decision_t *d) {
  char why[256];
  rc_advice_t *a = r->advice;
  const int got = daemon_link_advice(r->link, a, why, sizeof why);
  if (got < 0) {
    fprintf(stderr, "%s: warning: step %zu: %s\n", prog, t + 1, why);
  }
  if (got <= 0) {
    return;
  }
  r->advices++;
  r->advice_s += a->seconds;
  int accept = a->lowered_m > 0.0 && a->added_steps == 0 && a->steps == mission->steps;
  if (accept && daemon_link_send_mission(r->link, r->mission_id, a->speed_mps, a->steps, t, why,
                                         sizeof why) != 0) {
    fprintf(stderr, "%s: warning: step %zu: advice not sent to reconfd: %s\n", prog, t + 1, why);
    accept = 0;
  }
  accept = accept && accept_advice(r, a, mission, d) == RC_OK;
  app_advice_print(stdout, a, accept, r->scenario->mission_form);
}

/* One step of the mission: the policy's choice (the library's, or reconfd's)
 * applied to the simulation. */
static rc_status_t step(const options_t *o, const rc_system_t *sys, resources_t *r,
                        rc_mission_t *mission, size_t t, step_row_t *row) {
  rc_sim_decision_t d;
  rc_sim_step_t out;
  snprintf(row->status, sizeof row->status, "planned");
  if (o->policy == POLICY_DAEMON) {
    choose_daemon(sys, r, mission, t, row, &d);
    if (r->advice != NULL && strcmp(row->status, "planned") == 0) {
      daemon_advice(r, mission, t, &d);
    }
  } else {
    rc_status_t st = rc_sim_decide(r->sim, (rc_sim_policy_t)o->policy, r->planner.planner,
                                   mission, t, &d);
    if (st != RC_OK) {
      fprintf(stderr, "%s: step %zu: %s failed: %s\n", prog, t + 1, policy_names[o->policy],
              rc_strerror(st));
      return st;
    }
    snprintf(row->status, sizeof row->status, "%s", d.status);
    if (o->policy == POLICY_MCTSUP && o->explain_step == t + 1 &&
        strcmp(d.status, "planned") == 0) {
      r->alternative_count = rc_parallel_root_alternatives(r->planner.planner, r->alternatives,
                                                           RC_MAX_CONFIGURATIONS);
      r->explained_iterations = rc_sim_plan(r->sim)->stats.iterations;
      r->explained = 1;
    }
    if (r->advisor && o->policy == POLICY_MCTSUP && strcmp(d.status, "planned") == 0 &&
        (st = advise(o, r, mission, t, &d)) != RC_OK) {
      return st;
    }
  }
  rc_status_t st = rc_sim_apply(r->sim, mission, t, &d, &out);
  if (st != RC_OK) {
    fprintf(stderr, "%s: step %zu: transition failed: %s\n", prog, t + 1, rc_strerror(st));
    return st;
  }
  r->previous = d.configuration;
  row->configuration = d.configuration;
  row->speed_mps = out.speed_mps; /* the true vehicle's: its own draw when uncertain */
  row->power_kw = out.power_kw;
  row->decision_s = d.decision_s;
  row->risk = out.risk;
  row->true_short = out.true_short;
  return RC_OK;
}

/* The mission update at the start of its step: the simulator's mission
 * changes, and reconfd is told with --policy daemon. */
static int apply_mission_update(const options_t *o, const rc_scenario_t *scenario,
                                rc_mission_t *mission, resources_t *r) {
  double speeds[RC_MAX_STEPS];
  memcpy(speeds, mission->speed_mps, sizeof speeds);
  memcpy(speeds + o->update_step - 1, o->update_speeds, o->update_count * sizeof(double));
  rc_mission_t updated;
  if (rc_mission_build_form(&updated, scenario->mission_form, &scenario->vessel,
                            &scenario->system, speeds, mission->steps) != RC_OK) {
    fprintf(stderr, "%s: --mission-update: %s\n", prog,
            scenario->mission_form == RC_MISSION_DEMANDS
                ? "a demand above the largest a mission may ask for"
                : "a speed above 50 m/s, or one the vessel model has no solution for");
    return APP_EXIT_USAGE;
  }
  double sd[RC_MAX_STEPS]; /* the scenario's uncertain demand, for the new speeds */
  rc_scenario_speed_sd(scenario, speeds, mission->steps, sd);
  rc_status_t st = rc_mission_set_speed_sd(&updated, sd, mission->steps);
  st = st ? st
          : rc_mission_set_sea_states(&updated, mission->sea_weight, mission->sea_factor,
                                      mission->sea_states); /* the weather stays */
  assert(st == RC_OK); /* the scenario's values were checked */
  (void)st;
  *mission = updated;
  if (r->link != NULL) {
    daemon_link_set_speed_sd(r->link, sd, mission->steps);
  }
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
  double lowered_m, given_up_m; /* accepted advice */
  unsigned added_steps, advices;
  double advice_s;
} run_result_t;

/* Steps that no allowed configuration can meet even with every unit new:
 * not an error, but every plan has risk 1 there, and the reader should know
 * why. */
static void print_unmeetable_steps(const rc_system_t *sys, const rc_mission_t *mission) {
  for (size_t t = 0; t < mission->steps; t++) {
    if (!rc_powerchain_step_can_be_met(sys, t, &mission->demand[t])) {
      printf("step %zu: no allowed configuration can deliver %.2f kW (%.2f kW from the "
             "generators) even with every unit new: risk 1 whatever the plan\n",
             t + 1, mission->demand[t].stage[0], mission->demand[t].stage[1]);
    }
  }
}

/* --explain: the alternatives of the explained step's decision, one line
 * each, the chosen one marked; docs/planner.md ("Explaining a decision")
 * reads this block. */
static void print_explanation(const options_t *o, const rc_system_t *sys, const resources_t *r) {
  if (!r->explained) {
    printf("explain step %zu: no explanation: the planner fell back at that step\n",
           o->explain_step);
    return;
  }
  printf("explain step %zu: %zu allowed configurations, %llu iterations (visits: per "
         "first configuration; value: mean return of those iterations; continuation_risk, "
         "success, loss: summed risk, probability of no shortfall and the objective's loss "
         "(%s) of the best sequence starting with it, on all particles)\n",
         o->explain_step, r->alternative_count, (unsigned long long)r->explained_iterations,
         app_objective_names[o->objective]);
  columns_t columns;
  columns_init(&columns, sys, r->scenario->mission_form);
  const int width = columns.configuration_width;
  printf("%6s %-*s %10s %10s %17s %8s %10s %s\n", "chosen", width, "configuration", "visits",
         "value", "continuation_risk", "success", "loss", "in_search");
  for (size_t k = 0; k < r->alternative_count; k++) {
    const rc_alternative_t *a = &r->alternatives[k];
    char name[RC_CONFIGURATION_NAME_MAX];
    printf("%6s %-*s %10llu %10.4f %17.4f %8.4f %10.6f %s\n", a->chosen ? "*" : "", width,
           app_configuration_name(sys, a->configuration, name, sizeof name),
           (unsigned long long)a->visits, a->value, a->continuation_risk, a->continuation_success,
           a->continuation_loss, a->continuation_exact ? "exact" : "estimated");
  }
}

static int run(const options_t *o, const rc_scenario_t *scenario, const rc_mission_t *planned,
               resources_t *r, run_result_t *res) {
  const rc_system_t *sys = &scenario->system;
  rc_mission_t live = *planned; /* the mission as known at each step */
  rc_mission_t *mission = &live;
  rc_status_t st = rc_sim_start(r->sim, o->shared.seed, NULL);
  r->previous = rc_system_standard(sys);
  r->lowered_m = r->given_up_m = r->advice_s = 0.0;
  r->added_steps = r->advices = 0;
  if (st != RC_OK) {
    fprintf(stderr, "%s: sampling the initial particle set: %s\n", prog, rc_strerror(st));
    return APP_EXIT_FAILURE;
  }
  const int table = !o->quiet;
  static columns_t columns;
  columns_init(&columns, sys, r->scenario->mission_form);
  if (table) {
    printf("reconf-sim: %zu steps, %zu particles (%s), seed %llu, policy %s, monitor %s\n",
           mission->steps, o->particles, particle_set_names[o->particle_set],
           (unsigned long long)o->shared.seed, policy_names[o->policy], monitor_names[o->monitor]);
    print_header(&columns);
  }
  if (r->csv && table) {
    csv_header(r->csv, &columns);
  }
  for (size_t t = 0; t < mission->steps; t++) {
    step_row_t row = {.step = t};
    if (o->update_step == t + 1) {
      int rc = apply_mission_update(o, scenario, mission, r);
      if (rc != 0) {
        return rc;
      }
    }
    if (step(o, sys, r, mission, t, &row) != RC_OK) {
      return APP_EXIT_FAILURE;
    }
    if (table) {
      compute_quartiles(sys, rc_sim_estimate(r->sim), r->scratch, &row);
      print_row(&columns, &row);
      if (r->csv) {
        csv_row(r->csv, &columns, &row);
      }
      if (app_stdout_failed()) {
        return APP_EXIT_FAILURE; /* main says why: stdout cannot be written */
      }
    }
  }
  rc_sim_summary_t s;
  rc_sim_summary(r->sim, &s);
  *res = (run_result_t){
      .success = s.success,
      .first_short = s.first_short,
      .summed_risk = s.summed_risk,
      .decision_s_mean = s.decision_s / (double)mission->steps,
      .lowered_m = r->lowered_m,
      .given_up_m = r->given_up_m,
      .added_steps = r->added_steps,
      .advices = r->advices,
      .advice_s = r->advice_s,
  };
  if (!table) {
    return 0;
  }
  printf("summary: summed risk %.4f, last-step risk %.4f over %zu steps, decisions %.3f s\n",
         s.summed_risk, s.last_risk, mission->steps, s.decision_s);
  if (s.unplannable) {
    printf("no allowed configuration on %zu step%s: configuration none, risk 1\n", s.unplannable,
           s.unplannable == 1 ? "" : "s");
  }
  print_unmeetable_steps(sys, mission);
  if (r->advisor) {
    printf("advice: sought on %u step%s (%.3f s); accepted: %.0f m lowered, %.0f m given up, "
           "%u step%s added\n",
           r->advices, r->advices == 1 ? "" : "s", r->advice_s, r->lowered_m, r->given_up_m,
           r->added_steps, r->added_steps == 1 ? "" : "s");
  }
  if (o->explain_step) {
    print_explanation(o, sys, r);
  }
  if (o->monitor == MONITOR_PF) {
    if (s.short_steps) {
      printf("true vehicle: short on %zu step%s, first on step %zu\n", s.short_steps,
             s.short_steps == 1 ? "" : "s", s.first_short);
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

/* The evaluation CSV's two comment lines (docs/results.md): every setting
 * that changes a run's result, in one canonical line that is the same for
 * every shard of one evaluation (tools/merge_eval compares it), then the
 * shard. */
static void evaluation_settings(FILE *f, const options_t *o, const rc_scenario_t *scenario) {
  fprintf(f, "# settings: runs=%llu seed=%llu policies=", (unsigned long long)o->runs,
          (unsigned long long)o->shared.seed);
  for (size_t p = 0; p < o->policy_count; p++) {
    fprintf(f, "%s%s", p ? "+" : "", policy_names[o->policies[p]]);
  }
  const rc_planner_config_t *c = &o->planner;
  fprintf(f,
          " monitor=%s particles=%zu iterations=%llu deadline_ms=%.17g rollout=%s"
          " rollout_particles=%zu exploration=%.17g exact_margin=%.17g objective=%s"
          " change_penalty=%.17g improve_kicks=%u improve_kick_share=%.17g"
          " improve_min_kicks=%u memory_mib=%.17g rollout_integrator=%s leak_integrator=%s"
          " rk4_substeps=%u"
          " exact_sequences=%llu threads=%u mission_update=%s demand_model=%s scenario=%s"
          " system=%016llx",
          monitor_names[o->monitor], o->particles, (unsigned long long)c->iterations,
          c->deadline_ms, rollout_names[o->rollout], c->rollout_particles, c->exploration,
          c->exact_margin, app_objective_names[o->objective], c->change_penalty, c->improve_kicks,
          c->improve_kick_share, c->improve_min_kicks, o->shared.memory_mib,
          integrator_names[o->rollout_integrator], leak_integrator_names[o->leak_integrator],
          o->rk4_substeps,
          (unsigned long long)c->exact_sequences, o->threads,
          o->mission_update ? o->mission_update : "none", app_demand_model_names[o->demand_model],
          o->shared.scenario_path ? o->shared.scenario_path : "built-in",
          (unsigned long long)rc_system_fingerprint(&scenario->system));
  /* Always written since the default became sobol: a line without it is an
   * older random run's, which must not merge with a Sobol one. */
  fprintf(f, " particle_set=%s", particle_set_names[o->particle_set]);
  if (o->advice.min_success > 0.0) { /* only then: without advice the line stays as it was */
    fprintf(f, " min_success=%.17g max_loss_m=%.17g max_added_steps=%u accept_advice=%d",
            o->advice.min_success, o->advice.max_loss_m, o->advice.max_added_steps,
            o->accept_advice);
  }
  fputc('\n', f);
  fprintf(f, "# shard: %llu/%llu\n", (unsigned long long)o->shard_index,
          (unsigned long long)o->shard_count);
}

/* One progress line on stderr; a shard names itself and the whole count,
 * so that the lines of shards running side by side can be told apart. */
static void print_progress(const options_t *o, uint64_t done, uint64_t mine, double elapsed) {
  char shard[96] = "";
  if (o->shard_count > 1) {
    snprintf(shard, sizeof shard, "shard %llu/%llu: ", (unsigned long long)o->shard_index,
             (unsigned long long)o->shard_count);
  }
  fprintf(stderr, "%s: %s%llu/%llu runs", prog, shard, (unsigned long long)done,
          (unsigned long long)mine);
  if (o->shard_count > 1) {
    fprintf(stderr, " of this shard (%llu in all)", (unsigned long long)o->runs);
  }
  fprintf(stderr, ", %.2f runs/s, about %.0f s left\n", (double)done / elapsed,
          elapsed / (double)done * (double)(mine - done));
}

/* --runs: every run of this shard for every policy, one CSV row each, a
 * summary per policy, and progress on stderr. */
static int evaluate(const options_t *o, const rc_scenario_t *scenario, const rc_mission_t *mission,
                    resources_t *r) {
  evaluation_settings(r->csv, o, scenario);
  const int advice = o->advice.min_success > 0.0;
  fprintf(r->csv, "run,seed,policy,success,first_short_step,summed_risk,decision_s_mean%s\n",
          advice ? ",advices,lowered_m,given_up_m,added_steps,advice_s" : "");
  size_t successes[POLICY_COUNT] = {0}, count[POLICY_COUNT] = {0};
  double risk_sum[POLICY_COUNT] = {0}, decision_sum[POLICY_COUNT] = {0};
  const uint64_t mine = (o->runs + o->shard_count - o->shard_index) / o->shard_count;
  const double start = app_monotonic_s();
  uint64_t done = 0;
  for (uint64_t k = o->shard_index - 1; k < o->runs; k += o->shard_count) {
    for (size_t p = 0; p < o->policy_count; p++) {
      options_t ro = *o;
      ro.shared.seed = o->shared.seed + k;
      ro.policy = o->policies[p];
      ro.quiet = 1;
      run_result_t res;
      int rc = run(&ro, scenario, mission, r, &res);
      if (rc != 0) {
        return rc;
      }
      fprintf(r->csv, "%llu,%llu,%s,%d,", (unsigned long long)k + 1,
              (unsigned long long)ro.shared.seed, policy_names[ro.policy], res.success);
      if (res.first_short) {
        fprintf(r->csv, "%zu", res.first_short);
      }
      fprintf(r->csv, ",%.6g,%.6g", res.summed_risk, res.decision_s_mean);
      if (advice) {
        fprintf(r->csv, ",%u,%.6g,%.6g,%u,%.6g", res.advices, res.lowered_m, res.given_up_m,
                res.added_steps, res.advice_s);
      }
      fputc('\n', r->csv);
      successes[p] += (size_t)res.success;
      count[p]++;
      risk_sum[p] += res.summed_risk;
      decision_sum[p] += res.decision_s_mean;
    }
    done++;
    const double elapsed = app_monotonic_s() - start;
    if (done == mine || done % (mine < 20 ? 1 : mine / 20) == 0) {
      print_progress(o, done, mine, elapsed);
    }
  }
  printf("reconf-sim evaluation: %llu runs (shard %llu/%llu), seeds from %llu, %zu particles, "
         "monitor %s\n",
         (unsigned long long)mine, (unsigned long long)o->shard_index,
         (unsigned long long)o->shard_count, (unsigned long long)o->shared.seed, o->particles,
         monitor_names[o->monitor]);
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

/* The option tables name the library's enums in their order. */
static int names_agree(void) {
  for (int i = 0; rollout_names[i]; i++) {
    rc_rollout_policy_t p;
    if (rc_rollout_policy_parse(rollout_names[i], &p) != RC_OK || (int)p != i) {
      return 0;
    }
  }
  for (int i = 0; i < POLICY_DAEMON; i++) { /* the in-process policies are the library's */
    rc_sim_policy_t p;
    if (rc_sim_policy_parse(policy_names[i], &p) != RC_OK || (int)p != i) {
      return 0;
    }
  }
  for (int i = 0; monitor_names[i]; i++) {
    rc_sim_monitor_t m;
    if (rc_sim_monitor_parse(monitor_names[i], &m) != RC_OK || (int)m != i) {
      return 0;
    }
  }
  if (strcmp(rc_particle_set_name(RC_DEFAULT_PARTICLE_SET), "sobol") != 0) {
    return 0; /* the option's .def above is out of step with the library */
  }
  for (int i = 0; particle_set_names[i]; i++) {
    rc_particle_set_t k;
    if (rc_particle_set_parse(particle_set_names[i], &k) != RC_OK || (int)k != i) {
      return 0;
    }
  }
  for (int i = 0; app_demand_model_names[i]; i++) {
    rc_demand_model_t m;
    if (rc_demand_model_parse(app_demand_model_names[i], &m) != RC_OK || (int)m != i) {
      return 0;
    }
  }
  return app_objective_names_agree() && (int)RC_INTEGRATOR_CVODE == 0 && (int)RC_INTEGRATOR_RK4 == 1;
}

static int sim_main(int argc, char **argv) {
  if (!names_agree()) {
    fprintf(stderr, "%s: internal error: option names out of step with the library\n", prog);
    return APP_EXIT_FAILURE;
  }
  options_t o;
  int rc = parse_args(argc, argv, &o);
  if (rc >= 0) {
    return rc;
  }
  if (o.kind_keys) {
    return print_kind_keys();
  }
  static rc_scenario_t scenario;
  if (app_load_scenario(prog, o.shared.scenario_path, &scenario) != 0) {
    return APP_EXIT_USAGE;
  }
  set_leak_integrator(&scenario.system, o.leak_integrator);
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
  for (size_t k = 0; k < o.update_count; k++) { /* speeds or demands: the scenario says */
    if (o.update_speeds[k] > mission.value_max) {
      fprintf(stderr, "%s: --mission-update '%s': %s %g is out of range: 0 to %g %s\n", prog,
              o.mission_update, mission.form == RC_MISSION_DEMANDS ? "demand" : "speed",
              o.update_speeds[k], mission.value_max,
              mission.form == RC_MISSION_DEMANDS ? scenario.system.stage[0].unit : "m/s");
      return APP_EXIT_USAGE;
    }
  }
  if (o.explain_step > mission.steps) {
    fprintf(stderr, "%s: --explain %zu: the mission has %zu steps\n", prog, o.explain_step,
            mission.steps);
    return APP_EXIT_USAGE;
  }
  o.advice.max_loss_m =
      app_advice_loss_m(o.loss_fraction, o.loss_value, &mission, o.advice.step_s);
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

/* Every exit goes through here: a failed write to stdout (a full disk, a
 * closed pipe) turns a success into exit status 1. */
int main(int argc, char **argv) { return app_stdout_status(prog, sim_main(argc, argv)); }
