/* One table of command-line options per application: each entry names the
 * option, how its value is parsed and checked, where it goes, its default
 * and its help line. The parser, the defaults and --help all come from the
 * table, so an option and its default live in one place. Bad input (an
 * unknown option, a missing or superfluous value, a value out of range, a
 * stray argument) is reported in one line on stderr and gives
 * APP_EXIT_USAGE. */
#ifndef RECONF_APP_OPTIONS_H
#define RECONF_APP_OPTIONS_H

#include <stddef.h> /* offsetof, for the tables */
#include <stdint.h>
#include <stdio.h>

typedef enum {
  APP_OPT_FLAG,     /* no value; sets an int to 1 */
  APP_OPT_U64,      /* uint64_t in [umin, umax] */
  APP_OPT_SIZE,     /* size_t in [umin, umax] */
  APP_OPT_UNSIGNED, /* unsigned in [umin, umax] */
  APP_OPT_DOUBLE,   /* finite double in [dmin, dmax] */
  APP_OPT_STRING,   /* const char * pointing into argv (or at the default) */
  APP_OPT_CHOICE,   /* int: the index of the value in `choices` */
  APP_OPT_CUSTOM,   /* `parse` reads the value into the options struct */
  APP_OPT_SECTION,  /* not an option: a heading line in --help */
} app_opt_kind_t;

/* A custom parser: read `text` into `options` (the whole options struct).
 * 0 on success; -1 with a reason written to why[why_size]. */
typedef int (*app_opt_parse_fn)(const char *text, void *options, char *why, size_t why_size);

typedef struct {
  const char *name;     /* long name without the dashes; the heading for APP_OPT_SECTION */
  const char *metavar;  /* shown after the name in --help ("N", "FILE"); NULL for flags */
  app_opt_kind_t kind;
  size_t offset;        /* destination: offsetof(options struct, field) */
  uint64_t umin, umax;  /* integer kinds */
  double dmin, dmax;    /* APP_OPT_DOUBLE */
  const char *const *choices; /* APP_OPT_CHOICE: the names, NULL-terminated */
  app_opt_parse_fn parse;     /* APP_OPT_CUSTOM */
  /* The default, as text read by the same parser before the command line.
   * NULL: the destination keeps the value the caller put there (a library
   * default), which --help shows (except for custom options and strings). */
  const char *def;
  /* One or more lines ('\n' between them) of help. A `%R` in it is replaced
   * by the range ("1..100000") and `%C` by the choices ("pf, none"). The
   * default is appended as "   [value]" unless the help ends in ']' (then
   * it says the default itself). */
  const char *help;
} app_option_t;

/* A heading line in --help. */
#define APP_OPT_HEADING(title) {.name = (title), .kind = APP_OPT_SECTION}

typedef struct {
  const char *prog;
  const char *synopsis;    /* after "usage: prog " */
  const char *description; /* lines printed after the usage line */
  const char *epilogue;    /* lines printed after the options; may be NULL */
  const app_option_t *table;
  size_t count;
  size_t options_size;     /* sizeof the options struct */
} app_options_spec_t;

/* Options every application has. Each application's options struct starts
 * with this (its first member), so these entries of the table serve all. */
typedef struct {
  const char *scenario_path; /* NULL: the built-in reference scenario */
  uint64_t seed;
  double memory_mib;
} app_shared_options_t;

#define APP_OPTION_SCENARIO                                                                   \
  {.name = "scenario", .metavar = "FILE", .kind = APP_OPT_STRING,                            \
   .offset = offsetof(app_shared_options_t, scenario_path),                                  \
   .help = "the scenario: vessel, mission and system (docs/scenario.md, docs/system.md,\n"    \
           "scenarios/)   [the built-in reference]"}
#define APP_OPTION_SEED                                                                       \
  {.name = "seed", .metavar = "S", .kind = APP_OPT_U64,                                      \
   .offset = offsetof(app_shared_options_t, seed), .umin = 0, .umax = UINT64_MAX, .def = "1", \
   .help = "seed of every random draw"}
#define APP_OPTION_MEMORY_MIB                                                                 \
  {.name = "memory-mib", .metavar = "M", .kind = APP_OPT_DOUBLE,                             \
   .offset = offsetof(app_shared_options_t, memory_mib), .dmin = 0.001, .dmax = 1e6,         \
   .def = "64", .help = "planner arena in MiB (shared by the threads)"}

/* reconf-sim's and reconfd's --demand-model: the names of rc_demand_model_t
 * in its order (NULL-terminated), and the option at `off` (an int). */
extern const char *const app_demand_model_names[];
#define APP_OPTION_DEMAND_MODEL(off)                                                          \
  {.name = "demand-model", .metavar = "NAME", .kind = APP_OPT_CHOICE, .offset = (off),       \
   .choices = app_demand_model_names, .def = "distribution",                                 \
   .help = "what the planner knows of an uncertain demand (docs/scenario.md):\n"             \
           "distribution: each particle draws its own speed;\n"                              \
           "mean: every step at its mean speed"}

/* Apply the table's defaults to `options`, then parse argv. Returns -1 to go
 * on, 0 after printing --help or --version ("prog 0.1.0", the library's
 * rc_version_string) on stdout, or APP_EXIT_USAGE after one line on
 * stderr. When `given` is not NULL, given[i] is set to 1 for every entry i
 * of the table that the command line set (0 otherwise). */
int app_options_parse(const app_options_spec_t *spec, void *options, int argc, char **argv,
                      unsigned char *given);

/* The table entry named `name`, or NULL. */
const app_option_t *app_options_find(const app_options_spec_t *spec, const char *name);

/* Print the help generated from the table, with the defaults of `defaults`
 * (an options struct as app_options_parse leaves it before parsing argv). */
void app_options_help(const app_options_spec_t *spec, const void *defaults, FILE *out);

/* Report a bad value for option `name` in the one-line format of the parser:
 * "prog: --name 'value': why (see --help)". Returns APP_EXIT_USAGE. */
int app_options_bad(const app_options_spec_t *spec, const char *name, const char *value,
                    const char *why);

/* Report a problem that involves several options: "prog: why (see --help)".
 * Returns APP_EXIT_USAGE. */
int app_options_fail(const app_options_spec_t *spec, const char *why);

#endif
