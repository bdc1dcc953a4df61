/* An outside program using an installed reconf (tools/check_install builds
 * it against build/prefix with find_package and with pkg-config). It plans
 * one step of a mission with MCTSUP and checks the answer against an
 * exhaustive one:
 *   1. load the built-in reference or a scenario file (argv[1]);
 *   2. draw PARTICLES prior particles (seed 1) and run the mission up to its
 *      last HORIZON steps under the system's fallback (the standard
 *      configuration);
 *   3. plan the decision for the first of those steps (with its look-ahead
 *      over the rest);
 *   4. replay every sequence of allowed configurations over those steps on
 *      all particles and check that the plan has the least summed risk (on
 *      the reference it rests motor 1 at step 15, unlike the standard
 *      configuration), and that replaying the plan gives the step risks it
 *      predicted.
 * With CONSUMER_KIND the program first registers a unit kind of its own
 * (linear_wear_kind.c, the example of docs/kinds.md) and reads the scenario
 * with it, so that the same checks hold for a failure model reconf does not
 * ship. With CONSUMER_LCM (reconf::lcm, reconf-lcm.pc) the decision also goes
 * through reconfd's decision message: encoded, decoded by the checked
 * decoder and read back to the same configuration.
 * Prints "reconf VERSION: ..." and exits 0 when every check holds, 1 when
 * one fails, 2 for an unreadable scenario. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <reconf/reconf.h>
#ifdef CONSUMER_LCM
#include <reconf/messages.h>
#endif
#ifdef CONSUMER_KIND
#include "linear_wear_kind.h"
#endif

#define PARTICLES 200
#define ITERATIONS 2000
#define HORIZON 3 /* steps planned: the mission's last three */
#define ARENA_BYTES (16u << 20)

static int fail(const char *what) {
  fprintf(stderr, "consumer: %s\n", what);
  return 1;
}

/* Argument 1: a scenario file applied over the built-in reference. */
static int load_scenario(const char *path, rc_scenario_t *scenario) {
  rc_scenario_default(scenario);
  if (path == NULL) {
    return 0;
  }
  static char text[1 << 20];
  FILE *f = fopen(path, "rb");
  const size_t n = f ? fread(text, 1, sizeof text - 1, f) : 0;
  if (f == NULL || ferror(f) || n == sizeof text - 1) {
    fprintf(stderr, "consumer: %s: cannot read (or over 1 MiB)\n", path);
    if (f) {
      fclose(f);
    }
    return 2;
  }
  fclose(f);
  text[n] = '\0';
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
#ifdef CONSUMER_KIND
  const char *why = NULL;
  if (rc_kinds_add(&kinds, &linear_wear_kind, &why) != RC_OK) {
    fprintf(stderr, "consumer: the kind is refused: %s\n", why);
    return 1;
  }
#endif
  rc_scenario_error_t err;
  if (rc_scenario_parse_kinds(scenario, text, &kinds, &err) != RC_OK ||
      rc_scenario_validate(scenario, &err) != RC_OK) {
    fprintf(stderr, "consumer: %s:%d: %s\n", path, err.line, err.message);
    return 2;
  }
  return 0;
}

/* Exhaustive search over the steps from `first` on: set[d] holds the
 * particles at the start of step first + d. */
typedef struct {
  const rc_system_t *sys;
  const rc_mission_t *mission;
  rc_powerchain_t *pc;
  void *mem[HORIZON + 1];
  rc_particles_t set[HORIZON + 1];
  double best;      /* least summed risk found */
  size_t sequences; /* sequences evaluated */
} exhaustive_t;

static int search(exhaustive_t *ex, size_t first, size_t d, double summed) {
  if (d == HORIZON) {
    ex->best = summed < ex->best ? summed : ex->best;
    ex->sequences++;
    return 0;
  }
  uint16_t allowed[RC_MAX_CONFIGURATIONS];
  const size_t t = first + d, count = rc_system_allowed_list(ex->sys, t, allowed);
  for (size_t k = 0; k < count; k++) {
    const rc_demand_t *demand = &ex->mission->demand[t];
    if (rc_powerchain_transition(ex->pc, &ex->set[d], &ex->set[d + 1], allowed[k], demand) !=
        RC_OK) {
      return -1;
    }
    const double risk = rc_powerchain_risk(ex->sys, &ex->set[d + 1], allowed[k], demand);
    if (search(ex, first, d + 1, summed + risk) != 0) {
      return -1;
    }
  }
  return 0;
}

#ifdef CONSUMER_LCM
/* The plan as reconfd would publish it, read back through the checked path. */
static int check_message(const rc_system_t *sys, const rc_plan_t *plan, size_t step) {
  reconf_decision_t msg;
  rc_decision_storage_t storage;
  rc_message_decision_fill(&msg, &storage, sys, plan, -1, "consumer", (int32_t)step, 1, 0, 0,
                           "planned");
  static unsigned char buf[1 << 16];
  const int size = reconf_decision_t_encode(buf, 0, (int)sizeof buf, &msg);
  if (size <= 0) {
    return fail("cannot encode the decision message");
  }
  reconf_decision_t back;
  char why[256];
  int configuration = -2;
  if (rc_message_decision_decode(buf, (size_t)size, &back, why, sizeof why) != RC_OK) {
    fprintf(stderr, "consumer: decision refused: %s\n", why);
    return 1;
  }
  const rc_status_t st =
      rc_message_decision_read(&back, sys, step, &configuration, why, sizeof why);
  reconf_decision_t_decode_cleanup(&back);
  if (st != RC_OK) {
    fprintf(stderr, "consumer: decision unreadable: %s\n", why);
    return 1;
  }
  if (configuration != plan->chosen) {
    return fail("the decision message names another configuration than the plan");
  }
  printf("decision message: %d bytes, configuration %d read back\n", size, configuration);
  return 0;
}
#endif

int main(int argc, char **argv) {
  if (argc > 2) {
    fprintf(stderr, "usage: consumer [SCENARIO_FILE]\n");
    return 2;
  }
  if (strcmp(rc_version_string(), RC_VERSION_STRING) != 0) {
    return fail("library and header versions differ");
  }
  rc_scenario_t scenario;
  int rc = load_scenario(argc == 2 ? argv[1] : NULL, &scenario);
  if (rc != 0) {
    return rc;
  }
  const rc_system_t *sys = &scenario.system;
  rc_mission_t mission;
  if (rc_scenario_mission(&scenario, &mission) != RC_OK || mission.steps == 0) {
    return fail("cannot build the mission");
  }
  if (mission.steps < HORIZON) {
    return fail("the mission is shorter than the planned steps");
  }
  const size_t first = mission.steps - HORIZON;
  const size_t bytes = rc_particles_bytes(sys, PARTICLES);
  void *mem = malloc(bytes), *arena = malloc(ARENA_BYTES);
  rc_powerchain_t *pc = rc_powerchain_create(sys, PARTICLES);
  rc_particles_t root;
  if (!mem || !arena || !pc || rc_particles_init(&root, sys, PARTICLES, mem, bytes) != RC_OK) {
    return fail("cannot reserve memory");
  }
  rc_rng_t rng;
  rc_rng_seed(&rng, 1);
  if (rc_particles_sample_prior(&root, PARTICLES, sys, &rng) != RC_OK) {
    return fail("cannot sample the prior");
  }
  int previous = -1;
  for (size_t t = 0; t < first; t++) {
    previous = rc_system_fallback(sys, t);
    if (previous >= 0 &&
        rc_powerchain_transition(pc, &root, &root, (size_t)previous, &mission.demand[t]) != RC_OK) {
      return fail("a transition failed");
    }
  }

  rc_planner_config_t cfg;
  rc_planner_config_default(&cfg, PARTICLES);
  cfg.iterations = ITERATIONS;
  cfg.rollout_particles = PARTICLES; /* one model for tree and rollouts */
  cfg.objective = RC_OBJECTIVE_SUMMED_RISK; /* what the exhaustive search below minimises */
  const rc_model_t model = rc_powerchain_model(pc);
  rc_status_t st;
  rc_planner_t *planner = rc_planner_create(&cfg, &model, &model, arena, ARENA_BYTES, &st);
  rc_plan_t plan;
  if (planner == NULL ||
      (st = rc_planner_plan(planner, &root, &mission, first, previous, &rng, &plan)) != RC_OK) {
    fprintf(stderr, "consumer: planning failed: %s\n", rc_strerror(st));
    return 1;
  }

  /* The exhaustive answer: every sequence over the remaining steps. */
  exhaustive_t ex = {.sys = sys, .mission = &mission, .pc = pc, .best = INFINITY};
  for (size_t d = 0; d <= HORIZON; d++) {
    ex.mem[d] = malloc(bytes);
    if (!ex.mem[d] || rc_particles_init(&ex.set[d], sys, PARTICLES, ex.mem[d], bytes) != RC_OK) {
      return fail("cannot reserve memory");
    }
  }
  if (rc_particles_copy(&ex.set[0], &root) != RC_OK || search(&ex, first, 0, 0.0) != 0) {
    return fail("a replay failed");
  }
  printf("reconf %s: steps %zu-%zu of %zu, %zu sequences: planned", rc_version_string(), first + 1,
         mission.steps, mission.steps, ex.sequences);
  for (size_t d = 0; d < plan.steps && d < HORIZON; d++) {
    char name[RC_CONFIGURATION_NAME_MAX];
    printf(" %s", plan.plan[d] >= 0
                      ? rc_system_configuration_name(sys, (size_t)plan.plan[d], name, sizeof name)
                      : "none");
  }
  printf(", summed risk %.4f predicted, %.4f the least\n", plan.predicted_summed_risk, ex.best);
  if (plan.steps != HORIZON || plan.chosen != plan.plan[0] ||
      fabs(plan.predicted_summed_risk - ex.best) > 1e-9) {
    return fail("the plan is not one of least summed risk");
  }
  /* The plan's own sequence, replayed, has the risk the planner predicted. */
  double summed = 0.0;
  for (size_t d = 0; d < HORIZON; d++) {
    const int c = plan.plan[d];
    const rc_demand_t *demand = &mission.demand[first + d];
    if (c < 0 || !rc_system_allowed(sys, (size_t)c, first + d) ||
        rc_powerchain_transition(pc, &ex.set[d], &ex.set[d + 1], (size_t)c, demand) != RC_OK) {
      return fail("the plan holds a configuration that is not allowed");
    }
    const double risk = rc_powerchain_risk(sys, &ex.set[d + 1], (size_t)c, demand);
    if (fabs(risk - plan.predicted_risk[d]) > 1e-12) {
      return fail("the plan mispredicts a step's risk");
    }
    summed += risk;
  }
  if (fabs(summed - ex.best) > 1e-9) {
    return fail("the plan's replay is not of least summed risk");
  }
#ifdef CONSUMER_LCM
  rc = check_message(sys, &plan, first);
#endif
  for (size_t d = 0; d <= HORIZON; d++) {
    free(ex.mem[d]);
  }
  rc_powerchain_destroy(pc);
  free(mem);
  free(arena);
  return rc;
}
