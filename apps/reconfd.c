/* reconfd: the reconfiguration daemon for the vehicle computer. Listens for
 * health estimates and missions on LCM, answers each accepted estimate with
 * a decision, and sends a heartbeat every second. See docs/deployment.md. */
#define _POSIX_C_SOURCE 200809L /* sigaction, clock_gettime */

#include <getopt.h>
#include <ini.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "app_common.h"
#include "daemon.h"

static const char *prog = "reconfd";

/* Set by SIGINT and SIGTERM; the main loop polls it. */
static volatile sig_atomic_t stop_requested = 0;

static void on_signal(int signo) {
  (void)signo;
  stop_requested = 1;
}

#define TEXT_MAX 256

typedef struct {
  char lcm_url[TEXT_MAX];
  char channels[4][TEXT_MAX]; /* health, mission, decision, status */
  char scenario_path[TEXT_MAX];
  daemon_config_t daemon;
  double run_seconds; /* 0: until a signal */
} options_t;

static const char *const channel_keys[4] = {"health_channel", "mission_channel",
                                            "decision_channel", "status_channel"};

static void usage(FILE *out) {
  fprintf(out,
          "usage: %s [options]\n"
          "Plans a reconfiguration for every health estimate of the known mission.\n"
          "Every option can also be set in the [reconfd] section of --config FILE, with\n"
          "the option's name and '_' for '-' (lcm_url = ...); flags win over the file.\n"
          "\n"
          "  --config FILE           INI file with the settings below\n"
          "  --lcm-url URL           LCM provider   [udpm://239.255.76.67:7667?ttl=0]\n"
          "  --health-channel NAME   health estimates in   [RECONF_HEALTH]\n"
          "  --mission-channel NAME  missions and updates in   [RECONF_MISSION]\n"
          "  --decision-channel NAME decisions out   [RECONF_DECISION]\n"
          "  --status-channel NAME   heartbeat and rejections out (1 Hz)   [RECONF_STATUS]\n"
          "  --scenario FILE         the system and its models (docs/system.md,\n"
          "                          docs/scenario.md)   [built-in reference vessel]\n"
          "  --particles N           particles planned with (estimates are resampled)   [100]\n"
          "  --max-particles N       largest estimate accepted, 1..%d   [10000]\n"
          "  --iterations N          planner iterations, 0 = deadline only   [10000]\n"
          "  --deadline-ms MS        planner wall-clock budget, 0 = none   [0]\n"
          "  --memory-mib M          planner arena   [64]\n"
          "  --seed S                seed of the planner's draws   [1]\n"
          "  --threads T             root-parallel searches, 1..16   [1]\n"
          "  --run-seconds S         stop after S seconds, 0 = at SIGINT/SIGTERM   [0]\n"
          "  --help                  this text\n"
          "\n"
          "Exit status: 0 stopped cleanly, 1 failure at start, 2 bad settings.\n",
          prog, RC_MAX_PARTICLES);
}

/* Apply one setting by name (flag without dashes, '_' for '-'); 0 on
 * success, otherwise a message in why. */
static int set_option(options_t *o, const char *name, const char *value, const char **why) {
  uint64_t u;
  for (int c = 0; c < 4; c++) {
    if (strcmp(name, channel_keys[c]) == 0) {
      if (value[0] == '\0' || strlen(value) >= TEXT_MAX) {
        *why = "empty or too long";
        return -1;
      }
      snprintf(o->channels[c], TEXT_MAX, "%s", value);
      return 0;
    }
  }
  if (strcmp(name, "lcm_url") == 0 || strcmp(name, "scenario") == 0) {
    char *dst = name[0] == 'l' ? o->lcm_url : o->scenario_path;
    if (value[0] == '\0' || strlen(value) >= TEXT_MAX) {
      *why = "empty or too long";
      return -1;
    }
    snprintf(dst, TEXT_MAX, "%s", value);
    return 0;
  }
  if (strcmp(name, "particles") == 0 || strcmp(name, "max_particles") == 0) {
    if (app_parse_u64(value, 1, RC_MAX_PARTICLES, &u, why) != 0) {
      return -1;
    }
    *(name[0] == 'p' ? &o->daemon.particles : &o->daemon.max_particles) = (size_t)u;
    return 0;
  }
  if (strcmp(name, "iterations") == 0) {
    return app_parse_u64(value, 0, UINT32_MAX, &o->daemon.iterations, why);
  }
  if (strcmp(name, "seed") == 0) {
    return app_parse_u64(value, 0, UINT64_MAX, &o->daemon.seed, why);
  }
  if (strcmp(name, "deadline_ms") == 0) {
    return app_parse_double(value, 0.0, 1e9, &o->daemon.deadline_ms, why);
  }
  if (strcmp(name, "threads") == 0) {
    if (app_parse_u64(value, 1, RC_MAX_THREADS, &u, why) != 0) {
      return -1;
    }
    o->daemon.threads = (unsigned)u;
    return 0;
  }
  if (strcmp(name, "memory_mib") == 0) {
    return app_parse_double(value, 0.001, 1e6, &o->daemon.memory_mib, why);
  }
  if (strcmp(name, "run_seconds") == 0) {
    return app_parse_double(value, 0.0, 1e9, &o->run_seconds, why);
  }
  *why = "unknown setting";
  return -1;
}

typedef struct {
  options_t *o;
  const char *path;
  int failed;
} config_ctx_t;

static int on_config_entry(void *user, const char *section, const char *name, const char *value) {
  config_ctx_t *ctx = user;
  const char *why = NULL;
  if (ctx->failed) {
    return 1;
  }
  if (strcmp(section, "reconfd") != 0) {
    fprintf(stderr, "%s: %s: [%s] %s: unknown section (settings go in [reconfd])\n", prog,
            ctx->path, section, name);
  } else if (set_option(ctx->o, name, value, &why) != 0) {
    fprintf(stderr, "%s: %s: [reconfd] %s = '%s': %s\n", prog, ctx->path, name, value, why);
  } else {
    return 1;
  }
  ctx->failed = 1;
  return 0;
}

static int load_config(options_t *o, const char *path) {
  const char *why = NULL;
  char *text = app_read_file(path, 1u << 16, &why);
  if (text == NULL) {
    fprintf(stderr, "%s: --config %s: %s\n", prog, path, why);
    return APP_EXIT_USAGE;
  }
  config_ctx_t ctx = {.o = o, .path = path};
  int line = ini_parse_string(text, on_config_entry, &ctx);
  free(text);
  if (line != 0 && !ctx.failed) {
    fprintf(stderr, "%s: %s:%d: syntax error\n", prog, path, line);
  }
  return line != 0 ? APP_EXIT_USAGE : -1;
}

/* Returns -1 to go on, or an exit status. */
static int parse_args(int argc, char **argv, options_t *o) {
  static const struct option opts[] = {
      {"config", required_argument, NULL, 'c'},
      {"lcm-url", required_argument, NULL, 1},
      {"health-channel", required_argument, NULL, 1},
      {"mission-channel", required_argument, NULL, 1},
      {"decision-channel", required_argument, NULL, 1},
      {"status-channel", required_argument, NULL, 1},
      {"scenario", required_argument, NULL, 1},
      {"particles", required_argument, NULL, 1},
      {"max-particles", required_argument, NULL, 1},
      {"iterations", required_argument, NULL, 1},
      {"deadline-ms", required_argument, NULL, 1},
      {"memory-mib", required_argument, NULL, 1},
      {"seed", required_argument, NULL, 1},
      {"threads", required_argument, NULL, 1},
      {"run-seconds", required_argument, NULL, 1},
      {"help", no_argument, NULL, 'h'},
      {NULL, 0, NULL, 0},
  };
  memset(o, 0, sizeof *o);
  daemon_config_default(&o->daemon);
  snprintf(o->lcm_url, TEXT_MAX, "%s", "udpm://239.255.76.67:7667?ttl=0");
  const char *defaults[4] = {o->daemon.health_channel, o->daemon.mission_channel,
                             o->daemon.decision_channel, o->daemon.status_channel};
  for (int c = 0; c < 4; c++) {
    snprintf(o->channels[c], TEXT_MAX, "%s", defaults[c]);
  }
  /* Two passes: the config file first, then the flags over it. */
  opterr = 0;
  for (int pass = 0; pass < 2; pass++) {
    optind = 1;
    int c, index = 0;
    while ((c = getopt_long(argc, argv, ":h", opts, &index)) != -1) {
      if (c == 'h') {
        if (pass == 0) {
          usage(stdout);
          return 0;
        }
      } else if (c == 'c') {
        int rc = pass == 0 ? load_config(o, optarg) : -1;
        if (rc >= 0) {
          return rc;
        }
      } else if (c == 1) {
        if (pass == 1) {
          char name[64];
          snprintf(name, sizeof name, "%s", opts[index].name);
          for (char *p = name; *p; p++) {
            *p = *p == '-' ? '_' : *p;
          }
          const char *why = NULL;
          if (set_option(o, name, optarg, &why) != 0) {
            fprintf(stderr, "%s: --%s '%s': %s (see --help)\n", prog, opts[index].name, optarg,
                    why);
            return APP_EXIT_USAGE;
          }
        }
      } else {
        fprintf(stderr, "%s: %s option '%s' (see --help)\n", prog,
                c == ':' ? "missing value for" : "unknown", argv[optind - 1]);
        return APP_EXIT_USAGE;
      }
    }
  }
  if (optind < argc) {
    fprintf(stderr, "%s: unexpected argument '%s' (see --help)\n", prog, argv[optind]);
    return APP_EXIT_USAGE;
  }
  if (o->daemon.particles > o->daemon.max_particles) {
    fprintf(stderr, "%s: --particles %zu is above --max-particles %zu\n", prog,
            o->daemon.particles, o->daemon.max_particles);
    return APP_EXIT_USAGE;
  }
  if (o->daemon.iterations == 0 && !(o->daemon.deadline_ms > 0.0)) {
    fprintf(stderr, "%s: --iterations 0 needs a --deadline-ms\n", prog);
    return APP_EXIT_USAGE;
  }
  o->daemon.health_channel = o->channels[0];
  o->daemon.mission_channel = o->channels[1];
  o->daemon.decision_channel = o->channels[2];
  o->daemon.status_channel = o->channels[3];
  return -1;
}

int main(int argc, char **argv) {
  options_t o;
  int rc = parse_args(argc, argv, &o);
  if (rc >= 0) {
    return rc;
  }
  rc_scenario_t scenario;
  if (app_load_scenario(prog, o.scenario_path[0] ? o.scenario_path : NULL, &scenario) != 0) {
    return APP_EXIT_USAGE;
  }
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);

  lcm_t *lcm = lcm_create(o.lcm_url);
  if (lcm == NULL) {
    fprintf(stderr, "%s: cannot open LCM at '%s'\n", prog, o.lcm_url);
    return APP_EXIT_FAILURE;
  }
  char why[200];
  daemon_t *d = daemon_open(lcm, &o.daemon, &scenario, why, sizeof why);
  if (d == NULL) {
    fprintf(stderr, "%s: %s\n", prog, why);
    lcm_destroy(lcm);
    return APP_EXIT_FAILURE;
  }
  const rc_system_t *sys = &scenario.system;
  char groups[RC_MAX_GROUPS * (RC_NAME_MAX + 24)] = "";
  for (size_t g = 0; g < sys->groups; g++) {
    const size_t used = strlen(groups);
    snprintf(groups + used, sizeof groups - used, "%s%s (%zu)", g ? ", " : "",
             sys->group[g].name, sys->group[g].units);
  }
  fprintf(stderr,
          "%s: listening on %s (%s, %s), %zu particles, %llu iterations; system: %s, %zu "
          "configurations, fingerprint %016llx\n",
          prog, o.lcm_url, o.daemon.health_channel, o.daemon.mission_channel, o.daemon.particles,
          (unsigned long long)o.daemon.iterations, groups, sys->configurations,
          (unsigned long long)rc_system_fingerprint(sys));
  const double start = app_monotonic_s();
  double last_beat = -1.0;
  while (!stop_requested) {
    const double now = app_monotonic_s();
    if (o.run_seconds > 0.0 && now - start >= o.run_seconds) {
      break;
    }
    if (last_beat < 0.0 || now - last_beat >= 1.0) {
      daemon_heartbeat(d);
      last_beat = now;
    }
    lcm_handle_timeout(lcm, 100); /* < 0 on error; the loop retries */
  }
  daemon_counts_t c;
  daemon_counts(d, &c);
  fprintf(stderr, "%s: stopping: %llu accepted, %llu rejected, %llu decisions (%llu fallbacks)\n",
          prog, (unsigned long long)c.accepted, (unsigned long long)c.rejected,
          (unsigned long long)c.decisions, (unsigned long long)c.fallbacks);
  daemon_close(d);
  lcm_destroy(lcm);
  return 0;
}
