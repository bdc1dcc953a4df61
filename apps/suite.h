/* The plan-quality benchmark suite on disk (docs/suite.md): a directory with
 * index.csv (problem,seed,split,system,profile,steps), one scenario file
 * per problem and, once computed, references.csv (the best plans known).
 * Everything read here is checked: names, numbers, plans. */
#ifndef RECONF_SUITE_H
#define RECONF_SUITE_H

#include <stddef.h>
#include <stdint.h>

#include "plan_eval.h"
#include "reconf/reconf.h"

#define SUITE_MAX_PROBLEMS 256
#define SUITE_NAME_MAX 64

typedef struct {
  int known;             /* a row of references.csv was read for this problem */
  size_t particles;      /* the root set size the reference was computed for */
  double value;          /* summed risk of the plan */
  double lower_bound;    /* proven lower bound (== value when proven), 0 if none */
  int proven;            /* the value is the optimum (branch and bound completed) */
  char method[32];       /* which search found the plan */
  size_t steps;          /* the plan, once suite_case_open has checked it */
  int plan[RC_MAX_STEPS];
  char plan_text[RC_MAX_STEPS * (RC_CONFIGURATION_NAME_MAX + 1)]; /* as read */
} suite_reference_t;

typedef struct {
  char name[SUITE_NAME_MAX];
  uint64_t seed;   /* of the root particle set */
  int held_out;    /* split: 0 tune, 1 held_out */
  suite_reference_t reference;
} suite_problem_t;

typedef struct {
  char dir[512];
  size_t count;
  suite_problem_t problem[SUITE_MAX_PROBLEMS];
} suite_t;

/* Read DIR/index.csv, and DIR/references.csv when it exists (suite_t is
 * large: allocate it). On error print
 * "prog: FILE:LINE: what" and return -1. */
int suite_read(const char *prog, const char *dir, suite_t *suite);

/* Every row of a file in the references.csv format (any number per
 * problem, as reconf-bench --plans-out writes them): fn(user, problem, row)
 * with the plan as text (row->plan_text); fn returns non-zero to stop with
 * an error. On error print why and return -1. */
typedef int (*suite_plan_fn)(void *user, size_t problem, const suite_reference_t *row);
int suite_read_plans(const char *prog, const char *path, const suite_t *suite, suite_plan_fn fn,
                     void *user);

/* One problem ready to plan: its scenario, mission and root particles. */
typedef struct {
  rc_scenario_t scenario;
  rc_mission_t mission;
  eval_set_t root; /* filled by suite_case_open (eval_set_t memory) */
  size_t particles;
} suite_case_t;

/* Load problem k with `particles` root particles drawn from its seed, and
 * check its reference plan (if any) against the system. On
 * error print why and return an exit status (APP_EXIT_USAGE for a bad
 * file). */
int suite_case_open(const char *prog, suite_t *suite, size_t k, size_t particles,
                    suite_case_t *c);
void suite_case_close(suite_case_t *c);

/* Parse a plan written as configuration names separated by spaces ("-"
 * for a step that allows none). 0, or -1 with a message in why. */
int suite_parse_plan(const rc_system_t *sys, const char *text, int *plan, size_t steps,
                     char *why, size_t why_size);

/* Write the plan that way into buf. */
void suite_format_plan(const rc_system_t *sys, const int *plan, size_t steps, char *buf,
                       size_t size);

#endif
