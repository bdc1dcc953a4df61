/* reconfd: the reconfiguration daemon for the vehicle computer. Listens for
 * health estimates and missions on LCM, answers each accepted estimate with
 * a decision, and sends a heartbeat every second. See docs/deployment.md. */
#define _POSIX_C_SOURCE 200809L /* sigaction, clock_gettime */

#include <ini.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "app_advice.h"
#include "app_common.h"
#include "app_options.h"
#include "daemon.h"
#include "sd_notify.h"

static const char *prog = "reconfd";

/* Set by SIGINT and SIGTERM: the main loop polls it, and a running plan
 * stops within one iteration (the daemon's cfg.stop) and is answered with
 * the fallback. A lock-free atomic store is async-signal-safe. */
static atomic_int stop_requested;

static void on_signal(int signo) {
  (void)signo;
  atomic_store(&stop_requested, 1);
}

/* Longest text setting (URL, channel, path), flag or file. */
#define TEXT_MAX 256

typedef struct {
  app_shared_options_t shared; /* first: --scenario, --seed, --memory-mib */
  const char *config_path;
  const char *lcm_url;
  daemon_config_t cfg; /* the daemon's settings, defaults from daemon_config_default */
  double run_seconds;  /* 0: until a signal */
  const char *max_distance_loss; /* into cfg.loss_fraction, cfg.loss_value */
} options_t;

#define OPT(field) offsetof(options_t, field)

/* Every setting of reconfd, as a flag and (its name with '_' for '-') as a
 * key of the config file. Settings without a default here take the daemon's
 * (daemon_config_default), which --help shows. */
static const app_option_t option_table[] = {
    {.name = "config", .metavar = "FILE", .kind = APP_OPT_STRING, .offset = OPT(config_path),
     .help = "INI file with the settings below in a [reconfd] section"},
    APP_OPT_HEADING("LCM"),
    {.name = "lcm-url", .metavar = "URL", .kind = APP_OPT_STRING, .offset = OPT(lcm_url),
     .def = "udpm://239.255.76.67:7667?ttl=0", .help = "LCM provider"},
    {.name = "health-channel", .metavar = "NAME", .kind = APP_OPT_STRING,
     .offset = OPT(cfg.health_channel), .help = "health estimates in"},
    {.name = "mission-channel", .metavar = "NAME", .kind = APP_OPT_STRING,
     .offset = OPT(cfg.mission_channel), .help = "missions and updates in"},
    {.name = "decision-channel", .metavar = "NAME", .kind = APP_OPT_STRING,
     .offset = OPT(cfg.decision_channel), .help = "decisions out"},
    {.name = "status-channel", .metavar = "NAME", .kind = APP_OPT_STRING,
     .offset = OPT(cfg.status_channel), .help = "heartbeat and rejections out (1 Hz)"},
    APP_OPT_HEADING("planning (docs/planner.md)"),
    APP_OPTION_SCENARIO,
    {.name = "particles", .metavar = "N", .kind = APP_OPT_SIZE, .offset = OPT(cfg.particles),
     .umin = 1, .umax = RC_MAX_PARTICLES,
     .help = "particles planned with (estimates are resampled), %R"},
    {.name = "max-particles", .metavar = "N", .kind = APP_OPT_SIZE, .offset = OPT(cfg.max_particles),
     .umin = 1, .umax = RC_MAX_PARTICLES, .help = "largest estimate accepted, %R"},
    {.name = "iterations", .metavar = "N", .kind = APP_OPT_U64, .offset = OPT(cfg.iterations),
     .umin = 0, .umax = UINT32_MAX, .help = "planner iterations, 0 = deadline only"},
    {.name = "deadline-ms", .metavar = "MS", .kind = APP_OPT_DOUBLE, .offset = OPT(cfg.deadline_ms),
     .dmin = 0.0, .dmax = 1e9, .help = "planner wall-clock budget, 0 = none"},
    APP_OPTION_MEMORY_MIB,
    APP_OPTION_SEED,
    APP_OPTION_DEMAND_MODEL(OPT(cfg.demand_model)),
    {.name = "threads", .metavar = "T", .kind = APP_OPT_UNSIGNED, .offset = OPT(cfg.threads),
     .umin = 1, .umax = RC_MAX_THREADS,
     .help = "root-parallel searches, %R, each with 1/T of the\n"
             "iterations and of the arena"},
    APP_OPT_HEADING("mission advice (docs/advice.md)"),
    {.name = "advice-channel", .metavar = "NAME", .kind = APP_OPT_STRING,
     .offset = OPT(cfg.advice_channel), .help = "advice out (only when sought)"},
    {.name = "min-success", .metavar = "P", .kind = APP_OPT_DOUBLE, .offset = OPT(cfg.min_success),
     .dmin = 0.0, .dmax = 1.0,
     .help = "after a decision whose plan's success is below P, seek\n"
             "and publish advice   [0: off]"},
    {.name = "max-distance-loss", .metavar = "X", .kind = APP_OPT_STRING,
     .offset = OPT(max_distance_loss), .def = "0.1",
     .help = "distance the advice may give up over the mission: a\n"
             "fraction of its distance, or metres (20000m)"},
    {.name = "max-added-steps", .metavar = "N", .kind = APP_OPT_UNSIGNED,
     .offset = OPT(cfg.max_added_steps), .umin = 0, .umax = RC_MAX_STEPS,
     .help = "an arrival delay: up to N steps appended, %R"},
    {.name = "objective", .metavar = "NAME", .kind = APP_OPT_CHOICE, .offset = OPT(cfg.objective),
     .choices = app_objective_names, .help = "what the planner maximises: %C"},
    {.name = "improve-kicks", .metavar = "N", .kind = APP_OPT_UNSIGNED,
     .offset = OPT(cfg.improve_kicks), .umin = 0, .umax = RC_MAX_IMPROVE_KICKS,
     .help = "restarts of the local search, %R; 0 = none (the\n"
             "library's default, bounded by their work: docs/planner.md)"},
    {.name = "stall-iterations", .metavar = "N", .kind = APP_OPT_U64,
     .offset = OPT(cfg.stall_iterations), .umin = 0, .umax = UINT32_MAX,
     .help = "the tree search also ends after N iterations in a row\n"
             "without a better plan, %R; 0 = never (docs/planner.md)"},
    APP_OPT_HEADING("sessions, freshness and state (docs/deployment.md)"),
    {.name = "mission-id", .metavar = "ID", .kind = APP_OPT_STRING, .offset = OPT(cfg.mission_id),
     .help = "take only missions with this id (default: any mission\n"
             "on --mission-channel)"},
    {.name = "max-age-ms", .metavar = "MS", .kind = APP_OPT_DOUBLE, .offset = OPT(cfg.max_age_ms),
     .dmin = 0.0, .dmax = 1e9,
     .help = "refuse estimates whose timestamp_us is further than MS\n"
             "from now (stale), 0 = no limit"},
    {.name = "state-dir", .metavar = "DIR", .kind = APP_OPT_STRING, .offset = OPT(cfg.state_dir),
     .help = "keep the mission, sequences and last decision in DIR\n"
             "and restore them at start (default: none)"},
    APP_OPT_HEADING("life cycle"),
    {.name = "run-seconds", .metavar = "S", .kind = APP_OPT_DOUBLE, .offset = OPT(run_seconds),
     .dmin = 0.0, .dmax = 1e9, .def = "0",
     .help = "stop after S seconds, 0 = at SIGINT/SIGTERM"},
};

#define OPTION_COUNT (sizeof option_table / sizeof option_table[0])

/* The text values read from --config, one slot per table entry (the option's
 * pointer then points here). */
static char file_text[OPTION_COUNT][TEXT_MAX];

static const app_options_spec_t options_spec = {
    .prog = "reconfd",
    .synopsis = "[options]",
    .description =
        "Plans a reconfiguration for every health estimate of the known mission.\n"
        "Every option can also be set in the [reconfd] section of --config FILE, with\n"
        "the option's name and '_' for '-' (lcm_url = ...); flags win over the file.",
    .epilogue = "Exit status: 0 stopped cleanly, 1 failure at start, 2 bad settings.",
    .table = option_table,
    .count = OPTION_COUNT,
    .options_size = sizeof(options_t),
};

/* "1..100000", "0..1e+09": the range of a numeric option, as --help and the
 * flag parser (app_options.c) write it. */
static void format_range(const app_option_t *opt, char *buf, size_t size) {
  if (opt->kind == APP_OPT_DOUBLE) {
    snprintf(buf, size, "%g..%g", opt->dmin, opt->dmax);
  } else if (opt->umax == UINT64_MAX) {
    snprintf(buf, size, "%llu..2^64-1", (unsigned long long)opt->umin);
  } else {
    snprintf(buf, size, "%llu..%llu", (unsigned long long)opt->umin,
             (unsigned long long)opt->umax);
  }
}

/* Set `opt` in `o` from a config file's `value`, with the table's kind and
 * range. 0, or -1 with a reason in why. */
static int set_from_file(const app_option_t *opt, const char *value, options_t *o, char *why,
                         size_t why_size) {
  const char *reason = NULL;
  char range[80];
  void *dst = (char *)o + opt->offset;
  uint64_t u = 0;
  double d = 0.0;
  switch (opt->kind) {
  case APP_OPT_U64:
  case APP_OPT_SIZE:
  case APP_OPT_UNSIGNED:
    if (app_parse_u64(value, opt->umin, opt->umax, &u, &reason) != 0) {
      break;
    }
    if (opt->kind == APP_OPT_U64) {
      *(uint64_t *)dst = u;
    } else if (opt->kind == APP_OPT_SIZE) {
      *(size_t *)dst = (size_t)u;
    } else {
      *(unsigned *)dst = (unsigned)u;
    }
    return 0;
  case APP_OPT_DOUBLE:
    if (app_parse_double(value, opt->dmin, opt->dmax, &d, &reason) != 0) {
      break;
    }
    *(double *)dst = d;
    return 0;
  case APP_OPT_STRING:
    if (value[0] == '\0' || strlen(value) >= TEXT_MAX) {
      snprintf(why, why_size, "empty or too long");
      return -1;
    }
    {
      char *slot = file_text[opt - option_table];
      snprintf(slot, TEXT_MAX, "%s", value);
      *(const char **)dst = slot;
    }
    return 0;
  case APP_OPT_CHOICE:
    for (int k = 0; opt->choices[k] != NULL; k++) {
      if (strcmp(value, opt->choices[k]) == 0) {
        *(int *)dst = k;
        return 0;
      }
    }
    snprintf(why, why_size, "not one of the known names (reconfd --help)");
    return -1;
  default: /* reconfd has no other kinds */
    snprintf(why, why_size, "unknown setting");
    return -1;
  }
  format_range(opt, range, sizeof range);
  snprintf(why, why_size, "%s, must be %s", reason, range);
  return -1;
}

typedef struct {
  options_t *o;
  options_t *scratch;         /* takes the settings the command line overrides */
  const unsigned char *given; /* per table entry: set by a flag */
  const char *path;
  int failed;
} config_ctx_t;

static int on_config_entry(void *user, const char *section, const char *name, const char *value) {
  config_ctx_t *ctx = user;
  char why[200] = "unknown setting";
  if (ctx->failed) {
    return 1;
  }
  if (strcmp(section, "reconfd") != 0) {
    fprintf(stderr, "%s: %s: [%s] %s: unknown section (settings go in [reconfd])\n", prog,
            ctx->path, section, name);
    ctx->failed = 1;
    return 0;
  }
  /* The key is the flag's name with '_' for '-'; a file cannot name another file. */
  char flag[64];
  const app_option_t *opt = NULL;
  if (strlen(name) < sizeof flag && strchr(name, '-') == NULL) {
    snprintf(flag, sizeof flag, "%s", name);
    for (char *p = flag; *p; p++) {
      *p = *p == '_' ? '-' : *p;
    }
    opt = app_options_find(&options_spec, flag);
  }
  if (opt != NULL && opt->offset != OPT(config_path)) {
    const size_t index = (size_t)(opt - option_table);
    if (set_from_file(opt, value, ctx->given[index] ? ctx->scratch : ctx->o, why, sizeof why) ==
        0) {
      return 1;
    }
  }
  fprintf(stderr, "%s: %s: [reconfd] %s = '%s': %s\n", prog, ctx->path, name, value, why);
  ctx->failed = 1;
  return 0;
}

/* Read --config FILE into o, but for the settings the command line gave
 * (every key is still checked). -1 to go on, or an exit status. */
static int load_config(options_t *o, const unsigned char *given) {
  const char *path = o->config_path;
  const char *why = NULL;
  char *text = app_read_file(path, 1u << 16, &why);
  if (text == NULL) {
    fprintf(stderr, "%s: --config %s: %s\n", prog, path, why);
    return APP_EXIT_USAGE;
  }
  options_t *scratch = malloc(sizeof *scratch);
  if (scratch == NULL) {
    free(text);
    fprintf(stderr, "%s: out of memory\n", prog);
    return APP_EXIT_FAILURE;
  }
  memset(scratch, 0, sizeof *scratch);
  config_ctx_t ctx = {.o = o, .scratch = scratch, .given = given, .path = path};
  int reported = 0; /* a key given twice is refused, naming it */
  int line = app_ini_parse_unique(prog, path, text, on_config_entry, &ctx, &reported);
  free(text);
  free(scratch);
  if (line != 0 && !ctx.failed && !reported) {
    fprintf(stderr, "%s: %s:%d: syntax error\n", prog, path, line);
  }
  return line != 0 ? APP_EXIT_USAGE : -1;
}

/* The defaults, the flags, then --config under the flags. Returns -1 to go
 * on, or an exit status. */
static int parse_args(int argc, char **argv, options_t *o, daemon_config_t *cfg) {
  memset(o, 0, sizeof *o);
  daemon_config_default(&o->cfg);
  o->shared.seed = o->cfg.seed; /* the shared options live apart from the daemon's */
  o->shared.memory_mib = o->cfg.memory_mib;
  unsigned char given[OPTION_COUNT];
  int rc = app_options_parse(&options_spec, o, argc, argv, given);
  if (rc >= 0) {
    return rc;
  }
  for (size_t i = 0; i < OPTION_COUNT; i++) { /* text flags as long as file values */
    const app_option_t *opt = &option_table[i];
    const char *text = opt->kind == APP_OPT_STRING && given[i]
                           ? *(const char *const *)((const char *)o + opt->offset)
                           : NULL;
    if (text != NULL && strlen(text) >= TEXT_MAX) {
      return app_options_bad(&options_spec, opt->name, text, "too long");
    }
  }
  if (o->config_path != NULL && (rc = load_config(o, given)) >= 0) {
    return rc;
  }
  char why[200];
  if (o->cfg.particles > o->cfg.max_particles) {
    snprintf(why, sizeof why, "--particles %zu is above --max-particles %zu", o->cfg.particles,
             o->cfg.max_particles);
    return app_options_fail(&options_spec, why);
  }
  if (o->cfg.iterations == 0 && !(o->cfg.deadline_ms > 0.0)) {
    /* without either budget a plan would never end */
    return app_options_fail(&options_spec, "--iterations 0 needs a --deadline-ms above 0");
  }
  const char *reason = NULL;
  if (app_advice_parse_loss(o->max_distance_loss, &o->cfg.loss_fraction, &o->cfg.loss_value,
                            &reason) != 0) {
    snprintf(why, sizeof why, "max-distance-loss '%.40s': %s (a fraction 0..1 or metres: 20000m)",
             o->max_distance_loss, reason);
    return app_options_fail(&options_spec, why);
  }
  *cfg = o->cfg;
  cfg->seed = o->shared.seed;
  cfg->memory_mib = o->shared.memory_mib;
  return -1;
}

static int reconfd_main(int argc, char **argv) {
  /* first: a SIGTERM during start-up is a clean stop too */
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  if (!app_objective_names_agree()) {
    fprintf(stderr, "%s: internal error: objective names out of step with the library\n", prog);
    return APP_EXIT_FAILURE;
  }
  options_t o;
  daemon_config_t cfg;
  int rc = parse_args(argc, argv, &o, &cfg);
  if (rc >= 0) {
    return rc;
  }
  rc_scenario_t scenario;
  if (app_load_scenario(prog, o.shared.scenario_path, &scenario) != 0) {
    return APP_EXIT_USAGE;
  }
  const double min_mib = daemon_min_memory_mib(&cfg, &scenario);
  if (min_mib > 0.0 && cfg.memory_mib < min_mib) {
    fprintf(stderr, "%s: --memory-mib %g is too small: %zu particles on %u thread%s need at "
                    "least %.3f MiB (see --help)\n",
            prog, cfg.memory_mib, cfg.particles, cfg.threads, cfg.threads == 1 ? "" : "s",
            min_mib);
    return APP_EXIT_USAGE;
  }

  sd_notifier_t notifier;
  if (sd_notifier_open(&notifier) < 0) {
    fprintf(stderr, "%s: warning: $NOTIFY_SOCKET or $WATCHDOG_USEC malformed; not notifying "
                    "systemd\n", prog);
  }
  lcm_t *lcm = lcm_create(o.lcm_url);
  if (lcm == NULL) {
    fprintf(stderr, "%s: cannot open LCM at '%s'\n", prog, o.lcm_url);
    sd_notifier_close(&notifier);
    return APP_EXIT_FAILURE;
  }
  cfg.background = 1;
  cfg.stop = &stop_requested;
  cfg.notifier = &notifier;
  char why[320];
  daemon_t *d = daemon_open(lcm, &cfg, &scenario, why, sizeof why);
  if (d == NULL) {
    fprintf(stderr, "%s: %s\n", prog, why);
    lcm_destroy(lcm);
    sd_notifier_close(&notifier);
    return APP_EXIT_FAILURE;
  }
  const rc_system_t *sys = &scenario.system;
  char groups[RC_MAX_GROUPS * (RC_NAME_MAX + 24)] = "";
  for (size_t g = 0; g < sys->groups; g++) {
    const size_t used = strlen(groups);
    snprintf(groups + used, sizeof groups - used, "%s%s (%zu)", g ? ", " : "",
             sys->group[g].name, sys->group[g].units);
  }
  char deadline[48] = "no deadline"; /* said at start: it decides whether runs reproduce */
  if (cfg.deadline_ms > 0.0) {
    snprintf(deadline, sizeof deadline, "deadline %g ms", cfg.deadline_ms);
  }
  fprintf(stderr,
          "%s: listening on %s (%s, %s), %zu particles, %llu iterations, %s; system: %s, %zu "
          "configurations, fingerprint %016llx\n",
          prog, o.lcm_url, cfg.health_channel, cfg.mission_channel, cfg.particles,
          (unsigned long long)cfg.iterations, deadline, groups, sys->configurations,
          (unsigned long long)rc_system_fingerprint(sys));
  if (daemon_state_note(d)[0]) {
    fprintf(stderr, "%s: %s\n", prog, daemon_state_note(d));
  }
  daemon_heartbeat(d); /* at once: a client waiting for us sees the restart */
  sd_notifier_send(&notifier, "READY=1\nSTATUS=listening");
  const double start = app_monotonic_s();
  while (!atomic_load(&stop_requested)) {
    daemon_loop_alive(d);
    if (o.run_seconds > 0.0 && app_monotonic_s() - start >= o.run_seconds) {
      break;
    }
    lcm_handle_timeout(lcm, 50); /* < 0 on error; the loop retries */
  }
  sd_notifier_send(&notifier, "STOPPING=1");
  atomic_store(&stop_requested, 1); /* ends a running plan (answered with the fallback) */
  daemon_stop(d); /* joins the threads: the counts are final */
  daemon_counts_t c;
  daemon_counts(d, &c);
  fprintf(stderr,
          "%s: stopping: %llu accepted, %llu rejected, %llu decisions (%llu fallbacks); "
          "estimates: %llu received, %llu superseded, %llu stale; max latency %.1f ms\n",
          prog, (unsigned long long)c.accepted, (unsigned long long)c.rejected,
          (unsigned long long)c.decisions, (unsigned long long)c.fallbacks,
          (unsigned long long)c.health_received, (unsigned long long)c.superseded,
          (unsigned long long)c.stale, c.max_latency_ms);
  daemon_close(d);
  lcm_destroy(lcm);
  sd_notifier_close(&notifier);
  return 0;
}

/* A failed write to stdout (--help into a full disk) is a failure too. */
int main(int argc, char **argv) { return app_stdout_status(prog, reconfd_main(argc, argv)); }
