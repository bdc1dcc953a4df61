#include "app_options.h"

const char *const app_demand_model_names[] = {"distribution", "mean", NULL};

#include <stdlib.h>
#include <string.h>

#include "app_common.h"
#include "reconf/version.h"

/* Width of the option column in --help. */
#define HELP_COLUMN 21

static void *field(void *options, const app_option_t *opt) {
  return (char *)options + opt->offset;
}

static const void *cfield(const void *options, const app_option_t *opt) {
  return (const char *)options + opt->offset;
}

static void format_u64(uint64_t v, char *buf, size_t size) {
  if (v == UINT64_MAX) {
    snprintf(buf, size, "2^64-1");
  } else {
    snprintf(buf, size, "%llu", (unsigned long long)v);
  }
}

/* "1..100000", "0..1e+06" */
static void format_range(const app_option_t *opt, char *buf, size_t size) {
  if (opt->kind == APP_OPT_DOUBLE) {
    snprintf(buf, size, "%g..%g", opt->dmin, opt->dmax);
    return;
  }
  char lo[32], hi[32];
  format_u64(opt->umin, lo, sizeof lo);
  format_u64(opt->umax, hi, sizeof hi);
  snprintf(buf, size, "%s..%s", lo, hi);
}

/* "pf, none" */
static void format_choices(const app_option_t *opt, char *buf, size_t size) {
  size_t used = 0;
  buf[0] = '\0';
  for (size_t i = 0; opt->choices && opt->choices[i] && used < size; i++) {
    used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? ", " : "", opt->choices[i]);
  }
}

const app_option_t *app_options_find(const app_options_spec_t *spec, const char *name) {
  for (size_t i = 0; i < spec->count; i++) {
    if (spec->table[i].kind != APP_OPT_SECTION && strcmp(spec->table[i].name, name) == 0) {
      return &spec->table[i];
    }
  }
  return NULL;
}

int app_options_bad(const app_options_spec_t *spec, const char *name, const char *value,
                    const char *why) {
  fprintf(stderr, "%s: --%s '%s': %s (see --help)\n", spec->prog, name, value, why);
  return APP_EXIT_USAGE;
}

int app_options_fail(const app_options_spec_t *spec, const char *why) {
  fprintf(stderr, "%s: %s (see --help)\n", spec->prog, why);
  return APP_EXIT_USAGE;
}

/* Parse `text` for `opt` into `options`. 0, or -1 with a reason. */
static int parse_value(const app_option_t *opt, const char *text, void *options, char *why,
                       size_t why_size) {
  const char *reason = NULL;
  uint64_t u = 0;
  char range[80];
  switch (opt->kind) {
  case APP_OPT_U64:
  case APP_OPT_SIZE:
  case APP_OPT_UNSIGNED:
    if (app_parse_u64(text, opt->umin, opt->umax, &u, &reason) != 0) {
      format_range(opt, range, sizeof range);
      snprintf(why, why_size, "%s, must be %s", reason, range);
      return -1;
    }
    if (opt->kind == APP_OPT_U64) {
      *(uint64_t *)field(options, opt) = u;
    } else if (opt->kind == APP_OPT_SIZE) {
      *(size_t *)field(options, opt) = (size_t)u;
    } else {
      *(unsigned *)field(options, opt) = (unsigned)u;
    }
    return 0;
  case APP_OPT_DOUBLE: {
    double d;
    if (app_parse_double(text, opt->dmin, opt->dmax, &d, &reason) != 0) {
      format_range(opt, range, sizeof range);
      snprintf(why, why_size, "%s, must be %s", reason, range);
      return -1;
    }
    *(double *)field(options, opt) = d;
    return 0;
  }
  case APP_OPT_STRING:
    if (*text == '\0') {
      snprintf(why, why_size, "empty value");
      return -1;
    }
    *(const char **)field(options, opt) = text;
    return 0;
  case APP_OPT_CHOICE:
    for (int i = 0; opt->choices[i]; i++) {
      if (strcmp(text, opt->choices[i]) == 0) {
        *(int *)field(options, opt) = i;
        return 0;
      }
    }
    {
      char known[256];
      format_choices(opt, known, sizeof known);
      snprintf(why, why_size, "unknown %s (known: %s)", opt->name, known);
    }
    return -1;
  case APP_OPT_CUSTOM:
    return opt->parse(text, options, why, why_size);
  case APP_OPT_FLAG:
    *(int *)field(options, opt) = 1;
    return 0;
  case APP_OPT_SECTION:
    break;
  }
  snprintf(why, why_size, "not an option");
  return -1;
}

/* The default of `opt` in `defaults` as shown in --help, or "" for none. */
static void format_default(const app_option_t *opt, const void *defaults, char *buf,
                           size_t size) {
  buf[0] = '\0';
  switch (opt->kind) {
  case APP_OPT_U64:
    format_u64(*(const uint64_t *)cfield(defaults, opt), buf, size);
    break;
  case APP_OPT_SIZE:
    format_u64((uint64_t) * (const size_t *)cfield(defaults, opt), buf, size);
    break;
  case APP_OPT_UNSIGNED:
    format_u64((uint64_t) * (const unsigned *)cfield(defaults, opt), buf, size);
    break;
  case APP_OPT_DOUBLE:
    snprintf(buf, size, "%g", *(const double *)cfield(defaults, opt));
    break;
  case APP_OPT_STRING: {
    const char *s = *(const char *const *)cfield(defaults, opt);
    snprintf(buf, size, "%s", s ? s : "");
    break;
  }
  case APP_OPT_CHOICE: {
    int i = *(const int *)cfield(defaults, opt);
    snprintf(buf, size, "%s", i >= 0 ? opt->choices[i] : "");
    break;
  }
  case APP_OPT_CUSTOM:
    snprintf(buf, size, "%s", opt->def ? opt->def : "");
    break;
  case APP_OPT_FLAG:
  case APP_OPT_SECTION:
    break;
  }
}

/* The help text of `opt` with %R and %C expanded. */
static void expand_help(const app_option_t *opt, char *buf, size_t size) {
  size_t used = 0;
  for (const char *p = opt->help ? opt->help : ""; *p && used + 1 < size; p++) {
    char piece[256];
    if (p[0] == '%' && (p[1] == 'R' || p[1] == 'C')) {
      if (p[1] == 'R') {
        format_range(opt, piece, sizeof piece);
      } else {
        format_choices(opt, piece, sizeof piece);
      }
      used += (size_t)snprintf(buf + used, size - used, "%s", piece);
      used = used < size ? used : size - 1;
      p++;
    } else {
      buf[used++] = *p;
    }
  }
  buf[used < size ? used : size - 1] = '\0';
}

void app_options_help(const app_options_spec_t *spec, const void *defaults, FILE *out) {
  fprintf(out, "usage: %s %s\n", spec->prog, spec->synopsis);
  if (spec->description) {
    fprintf(out, "%s\n", spec->description);
  }
  fputc('\n', out);
  for (size_t i = 0; i < spec->count; i++) {
    const app_option_t *opt = &spec->table[i];
    if (opt->kind == APP_OPT_SECTION) {
      fprintf(out, "%s:\n", opt->name);
      continue;
    }
    char left[64], text[1024], def[256];
    snprintf(left, sizeof left, "  --%s%s%s", opt->name, opt->metavar ? " " : "",
             opt->metavar ? opt->metavar : "");
    expand_help(opt, text, sizeof text);
    format_default(opt, defaults, def, sizeof def);
    const size_t len = strlen(text);
    const int own_default = len > 0 && text[len - 1] == ']';
    fputs(left, out);
    if (strlen(left) + 1 > HELP_COLUMN - 1) {
      fputs("  ", out);
    } else {
      fprintf(out, "%*s", (int)(HELP_COLUMN - strlen(left)), "");
    }
    for (const char *p = text; *p; p++) {
      fputc(*p, out);
      if (*p == '\n') {
        fprintf(out, "%*s", HELP_COLUMN, "");
      }
    }
    if (!own_default && def[0]) {
      fprintf(out, "   [%s]", def);
    }
    fputc('\n', out);
  }
  fprintf(out, "  --help             this text\n");
  fprintf(out, "  --version          print the version and exit\n");
  if (spec->epilogue) {
    fprintf(out, "\n%s\n", spec->epilogue);
  }
}

int app_options_parse(const app_options_spec_t *spec, void *options, int argc, char **argv,
                      unsigned char *given) {
  char why[512];
  for (size_t i = 0; i < spec->count; i++) {
    const app_option_t *opt = &spec->table[i];
    if (given) {
      given[i] = 0;
    }
    if (opt->kind != APP_OPT_SECTION && opt->def != NULL &&
        parse_value(opt, opt->def, options, why, sizeof why) != 0) {
      fprintf(stderr, "%s: internal error: default of --%s: %s\n", spec->prog, opt->name, why);
      return APP_EXIT_FAILURE;
    }
  }
  void *defaults = malloc(spec->options_size);
  if (defaults == NULL) {
    fprintf(stderr, "%s: out of memory\n", spec->prog);
    return APP_EXIT_FAILURE;
  }
  memcpy(defaults, options, spec->options_size);
  int rc = -1, positional = 0;
  for (int a = 1; a < argc && rc < 0; a++) {
    const char *arg = argv[a];
    if (positional || arg[0] != '-' || arg[1] == '\0') {
      fprintf(stderr, "%s: unexpected argument '%s' (see --help)\n", spec->prog, arg);
      rc = APP_EXIT_USAGE;
      break;
    }
    if (strcmp(arg, "--") == 0) {
      positional = 1;
      continue;
    }
    if (strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0) {
      app_options_help(spec, defaults, stdout);
      rc = 0;
      break;
    }
    if (strcmp(arg, "--version") == 0) {
      printf("%s %s\n", spec->prog, rc_version_string());
      rc = 0;
      break;
    }
    if (arg[1] != '-') {
      fprintf(stderr, "%s: unknown option '%.2s' (see --help)\n", spec->prog, arg);
      rc = APP_EXIT_USAGE;
      break;
    }
    const char *eq = strchr(arg, '=');
    const size_t name_len = eq ? (size_t)(eq - arg - 2) : strlen(arg + 2);
    char name[64];
    const app_option_t *opt = NULL;
    if (name_len < sizeof name) {
      memcpy(name, arg + 2, name_len);
      name[name_len] = '\0';
      opt = app_options_find(spec, name);
    }
    if (opt == NULL) {
      fprintf(stderr, "%s: unknown option '%.*s' (see --help)\n", spec->prog, (int)(name_len + 2),
              arg);
      rc = APP_EXIT_USAGE;
      break;
    }
    const char *value = NULL;
    if (opt->kind == APP_OPT_FLAG) {
      if (eq) {
        fprintf(stderr, "%s: option '--%s' takes no value (see --help)\n", spec->prog, name);
        rc = APP_EXIT_USAGE;
        break;
      }
      value = "1";
    } else if (eq) {
      value = eq + 1;
    } else if (a + 1 < argc) {
      value = argv[++a];
    } else {
      fprintf(stderr, "%s: option '--%s' needs a value (see --help)\n", spec->prog, name);
      rc = APP_EXIT_USAGE;
      break;
    }
    if (parse_value(opt, value, options, why, sizeof why) != 0) {
      rc = app_options_bad(spec, name, value, why);
      break;
    }
    if (given) {
      given[opt - spec->table] = 1;
    }
  }
  free(defaults);
  return rc;
}
