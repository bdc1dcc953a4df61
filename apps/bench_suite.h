/* reconf-bench --suite: plan quality on the benchmark suite (docs/suite.md).
 * Every method plans the first decision of every problem from the same
 * root particles; the judge (plan_eval.h) replays the whole plan it answers
 * with, and the regret is that summed risk minus the reference's. */
#ifndef RECONF_BENCH_SUITE_H
#define RECONF_BENCH_SUITE_H

#include <stddef.h>

typedef struct {
  const char *dir;        /* the suite */
  const char *methods;    /* comma-separated method names, NULL = all */
  const char *budgets;    /* comma-separated budgets: 10k (iterations), 100ms, 1s, ... */
  const char *split;      /* "all", "tune" or "held_out" */
  const char *problem;    /* comma-separated parts: only problems whose name contains one */
  size_t particles;
  double memory_mib;
  int json;
  const char *check_method; /* the method the checks apply to */
  double check_mean;      /* > 0: exit 1 when its mean regret under a budget exceeds it */
  double check_worst;     /* > 0: ... or its worst regret */
  const char *plans_out;  /* NULL, or a file for every plan, in the references format */
} bench_suite_options_t;

/* Run it; returns an exit status. */
int bench_suite(const char *prog, const bench_suite_options_t *o);

#endif
