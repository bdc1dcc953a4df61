/* Scenarios (scenario.h): the built-in reference, the INI parser and the
 * dump that parses back to an identical scenario.
 *
 * The parser reads the text three times with libinih:
 * 1. [system] groups: the group names (or the base scenario's groups);
 * 2. each group section's kind and units: the system's structure, laid out
 *    (units, dimensions, every configuration) before any value is read;
 * 3. everything else: mission, vessel, electrical chain, the group defaults
 *    and unit overrides, [configurations] and [maintenance].
 * Every pass makes the same line checks (continuation lines), so syntax
 * errors are found in the first. Unit values are then composed: the base
 * (the reference's first unit of the kind for a group described anew, else
 * the unit's own), then the group section's values, then the unit
 * section's. Nothing is written to the caller's scenario unless all of it,
 * and the scenario-wide checks, succeed. */
#include "reconf/scenario.h"

#include <assert.h>
#include <ctype.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* What a key's values must satisfy: kind.h's ranges. */
typedef rc_range_t range_t;

typedef enum {
  KEY_NUMBER,      /* numbers at `offset` */
  KEY_GROUPS,      /* [system] groups */
  KEY_KIND,        /* a group's kind */
  KEY_UNITS,       /* a group's unit names */
  KEY_DELIVERS,    /* a group's stage */
  KEY_CHAIN,       /* [chain] stages, units, efficiencies, loads (pass 1) */
  KEY_ALLOWED,     /* [configurations] allowed */
  KEY_FORBIDDEN,   /* [configurations] forbidden */
  KEY_MAINTENANCE, /* [maintenance] UNIT */
} key_type_t;

#define NO_KIND (-1)

/* One key. Numbers of the fixed sections (mission, vessel, electrical) live
 * at `offset` in rc_scenario_t; model numbers (kind != NO_KIND: an index
 * into the key table's kinds) at `offset` in rc_unit_t, documented under
 * their kind's name and valid in every group section of that kind. A
 * scalar has max_len 1 and no count; a list stores its length at
 * count_offset (in the same struct). `lo` and `hi` are the sane limits on
 * top of the range (the smallest non-zero value, 0 for none, and the
 * largest) where `bounded`. */
typedef struct {
  rc_scenario_key_info_t info;
  key_type_t type;
  int kind;
  int group_only; /* may not be set in a unit section */
  size_t offset;
  size_t max_len;
  size_t count_offset;
  range_t range;
  int bounded;
  double lo, hi;
} key_def_t;

#define NO_COUNT SIZE_MAX

/* A key's numbers and a list's length live at offsets in a struct or in a
 * unit's block, which is read and written by copying (kind.h). */
static double read_double(const void *base, size_t offset) {
  double x;
  memcpy(&x, (const char *)base + offset, sizeof x);
  return x;
}

static void write_double(void *base, size_t offset, double x) {
  memcpy((char *)base + offset, &x, sizeof x);
}

static size_t read_size(const void *base, size_t offset) {
  size_t n;
  memcpy(&n, (const char *)base + offset, sizeof n);
  return n;
}

static void write_size(void *base, size_t offset, size_t n) {
  memcpy((char *)base + offset, &n, sizeof n);
}
#define OFF(member) offsetof(rc_scenario_t, member)
#define UOFF(member) offsetof(rc_unit_t, member)
#define SCALAR(sec, name, unit, member, range, meaning)                                       \
  {{sec, name, unit, meaning}, KEY_NUMBER, NO_KIND, 0, OFF(member), 1, NO_COUNT, range, 0, 0, 0}
#define LIST(sec, name, unit, member, hi, count, range, meaning)                               \
  {{sec, name, unit, meaning}, KEY_NUMBER, NO_KIND, 0, OFF(member), hi, count, range, 0, 0, 0}
#define UNIT_NUMBER(name, unit, member, range, meaning)                                       \
  {{"", name, unit, meaning}, KEY_NUMBER, NO_KIND, 0, UOFF(member), 1, NO_COUNT, range, 0, 0, 0}
#define STRUCTURE(sec, name, unit, type, meaning)                                             \
  {{sec, name, unit, meaning}, type, NO_KIND, 1, 0, 0, NO_COUNT, RC_RANGE_NONNEG, 0, 0, 0}

/* The fixed sections' keys. */
static const key_def_t fixed_keys[] = {
    LIST("mission", "speeds_mps", "m/s", speed_mps, RC_MAX_STEPS, OFF(steps), RC_RANGE_NONNEG,
         "required speed of each step; the list's length is the number of steps"),
    LIST("mission", "speeds_sd_mps", "m/s", speed_sd_mps, RC_MAX_STEPS, OFF(speed_sd_steps),
         RC_RANGE_NONNEG,
         "standard deviation of each step's speed (uncertain demand): one value per step, "
         "or one for every step"),
    SCALAR("mission", "speed_sd_fraction", "1", speed_sd_fraction, RC_RANGE_UNIT,
           "standard deviation of each step's speed as a fraction of the speed (instead of "
           "speeds_sd_mps)"),
    LIST("mission", "demands", "stage 0's unit", speed_mps, RC_MAX_STEPS, OFF(steps),
         RC_RANGE_NONNEG,
         "a demand mission (no vessel): the demand of the chain's first stage at each step, "
         "in its unit; the list's length is the number of steps"),
    LIST("mission", "demands_sd", "stage 0's unit", speed_sd_mps, RC_MAX_STEPS,
         OFF(speed_sd_steps), RC_RANGE_NONNEG,
         "standard deviation of each step's demand: one value per step, or one for every step"),
    SCALAR("mission", "demand_sd_fraction", "1", speed_sd_fraction, RC_RANGE_UNIT,
           "standard deviation of each step's demand as a fraction of the demand (instead of "
           "demands_sd)"),
    LIST("mission", "sea_state_weights", "1", sea_state_weight, RC_MAX_SEA_STATES, OFF(sea_states),
         RC_RANGE_SEA_WEIGHT,
         "weights of the sea states (uncertain demand; up to 8, none by default): a vehicle "
         "is in state k for the whole mission with probability w_k / sum w"),
    LIST("mission", "sea_state_speed_factors", "1", sea_state_speed_factor, RC_MAX_SEA_STATES,
         OFF(sea_factors), RC_RANGE_SEA_FACTOR,
         "each sea state's speed factor: every step's speed times f_k (as many as weights)"),
    LIST("mission", "sea_state_demand_factors", "1", sea_state_speed_factor, RC_MAX_SEA_STATES,
         OFF(sea_factors), RC_RANGE_SEA_FACTOR,
         "in a demand mission, each sea state's demand factor: every step's demand times f_k"),
    SCALAR("vessel", "mass_kg", "kg", vessel.mass_kg, RC_RANGE_POSITIVE,
           "ship mass M (Eq. 10; no effect in steady state)"),
    SCALAR("vessel", "thrust_deduction", "1", vessel.thrust_deduction, RC_RANGE_FRACTION,
           "thrust deduction coefficient t_d"),
    SCALAR("vessel", "water_resistance_coeff", "1", vessel.water_resistance_coeff,
           RC_RANGE_NONNEG, "C_F + C_R"),
    SCALAR("vessel", "air_resistance_coeff", "1", vessel.air_resistance_coeff, RC_RANGE_NONNEG,
           "C_air"),
    SCALAR("vessel", "frontal_area_m2", "m^2", vessel.frontal_area_m2, RC_RANGE_NONNEG,
           "advance facing area in the air A_T"),
    SCALAR("vessel", "wetted_area_m2", "m^2", vessel.wetted_area_m2, RC_RANGE_NONNEG,
           "wetted area S"),
    SCALAR("vessel", "water_density_kg_m3", "kg/m^3", vessel.water_density_kg_m3,
           RC_RANGE_POSITIVE, "sea water density rho_w"),
    SCALAR("vessel", "air_density_kg_m3", "kg/m^3", vessel.air_density_kg_m3, RC_RANGE_NONNEG,
           "air density rho_air"),
    SCALAR("vessel", "loss_factor", "1", vessel.loss_factor, RC_RANGE_POSITIVE,
           "propeller loss factor beta"),
    SCALAR("vessel", "propeller_diameter_m", "m", vessel.propeller_diameter_m, RC_RANGE_POSITIVE,
           "propeller diameter D"),
    SCALAR("vessel", "wake_fraction", "1", vessel.wake_fraction, RC_RANGE_FRACTION,
           "wakefield w"),
    SCALAR("vessel", "propellers", "1", vessel.propellers, RC_RANGE_POSITIVE,
           "propellers sharing the thrust equally"),
    SCALAR("vessel", "kt_intercept", "1", vessel.kt_intercept, RC_RANGE_POSITIVE,
           "K_T = kt_intercept - kt_slope J"),
    SCALAR("vessel", "kt_slope", "1", vessel.kt_slope, RC_RANGE_NONNEG, "see kt_intercept"),
    SCALAR("vessel", "kp_intercept", "1", vessel.kp_intercept, RC_RANGE_POSITIVE,
           "K_P = kp_intercept - kp_slope J"),
    SCALAR("vessel", "kp_slope", "1", vessel.kp_slope, RC_RANGE_NONNEG, "see kp_intercept"),
    SCALAR("electrical", "efficiency", "1", system.stage[1].efficiency, RC_RANGE_EFFICIENCY,
           "generator-to-motor efficiency eta (the reference chain's electrical stage)"),
    SCALAR("electrical", "hotel_load_kw", "kW", system.stage[1].load, RC_RANGE_NONNEG,
           "ship's own load, always drawn from the generators"),
    STRUCTURE("chain", "stages", "names", KEY_CHAIN,
              "the chain's stages, the mission's first; each feeds the one before it"),
    STRUCTURE("chain", "units", "units", KEY_CHAIN, "each stage's unit (kW, m^3/h, ...)"),
    STRUCTURE("chain", "efficiencies", "1", KEY_CHAIN,
              "each stage's efficiency into the stage it feeds, (0, 1]; the first 1"),
    STRUCTURE("chain", "loads", "stage's unit", KEY_CHAIN,
              "each stage's own load, drawn whatever the next stage asks, >= 0"),
    STRUCTURE("system", "groups", "names", KEY_GROUPS,
              "the groups of units, in order; each has its own section"),
    SCALAR("system", "max_switches", "1", system.max_switches, RC_RANGE_STEPS,
           "configuration switches a mission allows (docs/constraints.md); 0: no limit"),
    STRUCTURE("configurations", "allowed", "names", KEY_ALLOWED,
              "the only configurations the planner may choose, e.g. E1+E2/M2"),
    STRUCTURE("configurations", "forbidden", "names", KEY_FORBIDDEN,
              "configurations the planner may not choose (not with allowed)"),
    STRUCTURE("maintenance", "<unit>", "steps", KEY_MAINTENANCE,
              "1-based steps (N or N-M, comma-separated) on which the unit is out of service"),
};


#define FIXED_KEYS (sizeof fixed_keys / sizeof fixed_keys[0])

/* Every kind's group sections have these keys too: the structure first,
 * then the kind's own, then the reconfiguration constraints. */
static const key_def_t kind_structure_keys[] = {
    STRUCTURE("", "kind", "name", KEY_KIND, "failure model of the group (docs/kinds.md)"),
    STRUCTURE("", "units", "names", KEY_UNITS, "the group's units, 1 to 8 names"),
    STRUCTURE("", "delivers", "name",  KEY_DELIVERS,
              "the chain stage the group delivers to (in the reference electrical, D_t, or "
              "shaft, P); default: the kind's"),
};
static const key_def_t unit_keys[] = {
    UNIT_NUMBER("min_on_steps", "steps", min_on_steps, RC_RANGE_STEPS,
                "steps the unit runs at least once started (docs/constraints.md); 0: any"),
    UNIT_NUMBER("min_off_steps", "steps", min_off_steps, RC_RANGE_STEPS,
                "steps the unit stays off at least once stopped; 0: any"),
};
#define KIND_EXTRA_KEYS 5
#define MAX_KEYS (FIXED_KEYS + RC_KINDS_MAX * (RC_KIND_MAX_KEYS + KIND_EXTRA_KEYS))

/* The keys a text may set: the fixed ones, then each kind's. */
typedef struct {
  size_t count;
  size_t kinds;
  const rc_kind_t *kind[RC_KINDS_MAX];
  key_def_t key[MAX_KEYS];
} key_table_t;


/* Sane physical limits on top of each key's range: values the range admits
 * but the models cannot take (a boost pressure of 1e300 Pa overflows the
 * leak ODE, a step of 1e-300 h is below the solver's resolution). `lo`: the
 * smallest non-zero value (0: none); `hi`: the largest value. Documented in
 * docs/scenario.md ("Limits"); a key missing here has only its range. */
typedef struct {
  const char *section, *key;
  double lo, hi;
} bound_t;

static const bound_t bounds[] = {
    {"mission", "speeds_mps", 0.0, RC_MAX_SPEED_MPS},
    {"mission", "speeds_sd_mps", 0.0, RC_MAX_SPEED_MPS},
    {"mission", "demands", 0.0, RC_MAX_DEMAND},
    {"mission", "demands_sd", 0.0, RC_MAX_DEMAND},
    {"vessel", "mass_kg", 1.0, 1e10},
    {"vessel", "water_resistance_coeff", 0.0, 1.0},
    {"vessel", "air_resistance_coeff", 0.0, 10.0},
    {"vessel", "frontal_area_m2", 0.0, 1e5},
    {"vessel", "wetted_area_m2", 0.0, 1e6},
    {"vessel", "water_density_kg_m3", 100.0, 1e4},
    {"vessel", "air_density_kg_m3", 0.0, 100.0},
    {"vessel", "loss_factor", 1e-3, 1e3},
    {"vessel", "propeller_diameter_m", 0.01, 100.0},
    {"vessel", "propellers", 0.1, 100.0},
    {"vessel", "kt_intercept", 1e-3, 10.0},
    {"vessel", "kt_slope", 0.0, 10.0},
    {"vessel", "kp_intercept", 1e-4, 10.0},
    {"vessel", "kp_slope", 0.0, 10.0},
    {"electrical", "efficiency", 0.01, 1.0},
    {"electrical", "hotel_load_kw", 0.0, 1e6},
};

static const bound_t *fixed_bound(const key_def_t *k) {
  for (size_t i = 0; i < sizeof bounds / sizeof bounds[0]; i++) {
    if (strcmp(bounds[i].section, k->info.section) == 0 &&
        strcmp(bounds[i].key, k->info.key) == 0) {
      return &bounds[i];
    }
  }
  return NULL;
}

static void add_key(key_table_t *t, key_def_t k) {
  assert(t->count < MAX_KEYS);
  t->key[t->count++] = k;
}

/* A kind's keys, as key_def_t (section: the kind's name). */
static void add_kind(key_table_t *t, const rc_kind_t *kind) {
  for (size_t i = 0; i < t->kinds; i++) {
    if (t->kind[i] == kind || strcmp(t->kind[i]->name, kind->name) == 0) {
      return;
    }
  }
  if (t->kinds >= RC_KINDS_MAX) {
    return; /* a registry holds no more; a system's kinds are in it */
  }
  const int index = (int)t->kinds;
  t->kind[t->kinds++] = kind;
  for (size_t i = 0; i < sizeof kind_structure_keys / sizeof kind_structure_keys[0]; i++) {
    key_def_t k = kind_structure_keys[i];
    k.info.section = kind->name;
    k.kind = index;
    add_key(t, k);
  }
  const size_t model = offsetof(rc_unit_t, model);
  for (size_t i = 0; i < kind->keys; i++) {
    const rc_kind_key_t *kk = &kind->key[i];
    add_key(t, (key_def_t){{kind->name, kk->name, kk->unit, kk->meaning},
                           KEY_NUMBER,
                           index,
                           kk->group_wide,
                           model + kk->offset,
                           kk->max_len,
                           kk->max_len > 1 ? model + kk->count_offset : NO_COUNT,
                           kk->range,
                           1,
                           kk->lo,
                           kk->hi});
  }
  for (size_t i = 0; i < sizeof unit_keys / sizeof unit_keys[0]; i++) {
    key_def_t k = unit_keys[i];
    k.info.section = kind->name;
    k.kind = index;
    add_key(t, k);
  }
}

/* The fixed keys, then the keys of every kind of `kinds` and of `sys` (a
 * scenario's own kinds, which a registry may lack). */
static void build_keys(key_table_t *t, const rc_kinds_t *kinds, const rc_system_t *sys) {
  t->count = t->kinds = 0;
  for (size_t i = 0; i < FIXED_KEYS; i++) {
    key_def_t k = fixed_keys[i];
    const bound_t *b = fixed_bound(&k);
    if (b != NULL) {
      k.bounded = 1, k.lo = b->lo, k.hi = b->hi;
    }
    add_key(t, k);
  }
  for (size_t i = 0; kinds != NULL && i < kinds->count; i++) {
    add_kind(t, kinds->kind[i]);
  }
  for (size_t g = 0; sys != NULL && g < sys->groups; g++) {
    if (sys->group[g].kind != NULL) {
      add_kind(t, sys->group[g].kind);
    }
  }
}

/* The table's index of a kind, or NO_KIND. */
static int kind_index(const key_table_t *t, const rc_kind_t *kind) {
  for (size_t i = 0; i < t->kinds; i++) {
    if (t->kind[i] == kind) {
      return (int)i;
    }
  }
  return NO_KIND;
}

size_t rc_scenario_key_count(void) { return FIXED_KEYS; }

const rc_scenario_key_info_t *rc_scenario_key_info(size_t i) {
  return i < FIXED_KEYS ? &fixed_keys[i].info : NULL;
}

void rc_scenario_default(rc_scenario_t *s) {
  assert(s != NULL);
  static const double speeds[] = {4.4, 5.35, 4.2, 5.55, 4.5, 5.15, 4.2, 5.55,
                                  4.4, 5.45, 4.3, 5.9,  4.2, 6.0,  4.2, 6.1};
  memset(s, 0, sizeof *s);
  rc_vessel_params_default(&s->vessel);
  rc_system_reference(&s->system);
  s->steps = sizeof speeds / sizeof speeds[0];
  memcpy(s->speed_mps, speeds, sizeof speeds);
  s->speed_sd_steps = 1; /* one 0 for every step: the speeds are known */
}

static void set_error(rc_scenario_error_t *err, int line, const char *section, const char *key,
                      const char *fmt, ...) {
  if (err == NULL) {
    return;
  }
  err->line = line;
  snprintf(err->section, sizeof err->section, "%s", section ? section : "");
  snprintf(err->key, sizeof err->key, "%s", key ? key : "");
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err->message, sizeof err->message, fmt, ap);
  va_end(ap);
}

/* --- Names --- */

static const char *const reserved_sections[] = {"mission",     "vessel",         "electrical",
                                                "chain",       "system",         "configurations",
                                                "maintenance", "priors",         "initial"};

static int is_reserved(const char *name) {
  for (size_t i = 0; i < sizeof reserved_sections / sizeof reserved_sections[0]; i++) {
    if (strcmp(name, reserved_sections[i]) == 0) {
      return 1;
    }
  }
  return 0;
}

/* Letters, digits, '_' and '-', 1 to RC_NAME_MAX - 1 characters. */
static int valid_name(const char *s) {
  size_t n = 0;
  for (; s[n]; n++) {
    if (!(isalnum((unsigned char)s[n]) || s[n] == '_' || s[n] == '-')) {
      return 0;
    }
  }
  return n > 0 && n < RC_NAME_MAX;
}

static void unit_section(const rc_system_t *sys, size_t u, char *buf, size_t size) {
  snprintf(buf, size, "%s.%s", sys->group[sys->unit[u].group].name, sys->unit[u].name);
}

/* --- Parsing --- */

/* A line reader over a string that counts lines, so the handler knows
 * where it is (Debian's inih does not pass line numbers to handlers). */
typedef struct {
  const char *next;
  int line;
} string_stream_t;

static char *read_line(char *str, int num, void *stream) {
  string_stream_t *s = stream;
  if (*s->next == '\0' || num < 2) {
    return NULL;
  }
  int i = 0;
  while (i < num - 1 && *s->next != '\0') {
    char c = *s->next++;
    str[i++] = c;
    if (c == '\n') {
      break;
    }
  }
  str[i] = '\0';
  s->line++;
  return str;
}

enum { PASS_SYSTEM, PASS_GROUPS, PASS_VALUES };

/* Scopes of given values: 0 the fixed sections, then each group section,
 * then each unit section. */
#define SCOPE_FIXED 0
#define SCOPE_GROUP(g) (1 + (g))
#define SCOPE_UNIT(u) (1 + RC_MAX_GROUPS + (u))
#define SCOPES (1 + RC_MAX_GROUPS + RC_MAX_UNITS)

#define VALUE_MAX 256
#define PENDING_MAX (RC_CONFIGURATION_NAME_MAX + VALUE_MAX)

typedef struct {
  string_stream_t stream;
  int pass;
  const rc_scenario_t *base; /* the scenario the text applies to */
  rc_scenario_t work;        /* edits go here; copied out only on success */
  const rc_kinds_t *kinds;   /* the kinds a group may name */
  key_table_t table;         /* every key a text may set */
  rc_scenario_error_t error; /* the first error */
  int failed;
  rc_status_t status; /* the first error's code */
  /* Line checks, every pass. */
  int continuing; /* the last value line ended with a list separator */
  char cont_char; /* that separator */
  char cont_section[64];
  char cont_name[64];
  /* Pass 1: [chain] (stage names, units, efficiencies, loads) and
   * [system] groups. */
  int chain_line[4]; /* where each [chain] key was given; 0: not */
  size_t chain_count[4];
  char stage_name[RC_MAX_STAGES][RC_NAME_MAX];
  char stage_unit[RC_MAX_STAGES][RC_STAGE_UNIT_MAX];
  double stage_number[2][RC_MAX_STAGES]; /* efficiencies, loads */
  int electrical_line; /* the first line of [electrical]: the reference chain */
  int groups_line;
  size_t groups;
  char group_name[RC_MAX_GROUPS][RC_NAME_MAX];
  /* Pass 2: each group's kind and units. */
  int kind_line[RC_MAX_GROUPS];
  const rc_kind_t *kind[RC_MAX_GROUPS];
  int delivers_line[RC_MAX_GROUPS];
  char delivers[RC_MAX_GROUPS][RC_NAME_MAX]; /* the stage's name */
  int units_line[RC_MAX_GROUPS];
  size_t units[RC_MAX_GROUPS];
  char unit_name[RC_MAX_GROUPS][RC_MAX_GROUP_UNITS][RC_NAME_MAX];
  int relaid; /* the structure was described anew: configurations reset */
  /* Pass 3: values. Numbers of scoped keys go to scratch[scope]. */
  rc_unit_t scratch[SCOPES];
  size_t given_len[SCOPES][MAX_KEYS]; /* values parsed; 0 = not given */
  int given_line[SCOPES][MAX_KEYS];
  int allowed_line, forbidden_line;
  char pending[PENDING_MAX]; /* a configuration name continued after '+' or '/' */
  size_t listed_count;
  rc_configuration_t listed[RC_MAX_CONFIGURATIONS];
  int maintenance_line[RC_MAX_UNITS];
  uint64_t maintenance[RC_MAX_UNITS];
} parse_ctx_t;

static int fail(parse_ctx_t *ctx, rc_status_t status, const char *section, const char *key,
                const char *fmt, ...) {
  if (ctx->failed) {
    return 0;
  }
  ctx->failed = 1;
  ctx->status = status;
  ctx->error.line = ctx->stream.line;
  snprintf(ctx->error.section, sizeof ctx->error.section, "%s", section);
  snprintf(ctx->error.key, sizeof ctx->error.key, "%s", key);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(ctx->error.message, sizeof ctx->error.message, fmt, ap);
  va_end(ap);
  return 0;
}

/* The same, for a check made after a pass: the line is given. */
static int fail_at(parse_ctx_t *ctx, int line, rc_status_t status, const char *section,
                   const char *key, const char *message) {
  if (ctx->failed) {
    return 0;
  }
  fail(ctx, status, section, key, "%s", message);
  ctx->error.line = line;
  return 0;
}

static const char *range_text(range_t range) {
  switch (range) {
  case RC_RANGE_NONNEG:
    return "must be >= 0";
  case RC_RANGE_POSITIVE:
    return "must be > 0";
  case RC_RANGE_FRACTION:
    return "must be in [0, 1)";
  case RC_RANGE_UNIT:
    return "must be in [0, 1]";
  case RC_RANGE_EFFICIENCY:
    return "must be in (0, 1]";
  case RC_RANGE_STEPS:
    return "must be a whole number from 0 to 64";
  case RC_RANGE_SEA_WEIGHT:
    return "must be in (0, 1e6]";
  case RC_RANGE_SEA_FACTOR:
    return "must be in (0, 3]";
  }
  return "out of range";
}

static int in_range(double x, range_t range) {
  switch (range) {
  case RC_RANGE_NONNEG:
    return x >= 0.0;
  case RC_RANGE_POSITIVE:
    return x > 0.0;
  case RC_RANGE_FRACTION:
    return x >= 0.0 && x < 1.0;
  case RC_RANGE_UNIT:
    return x >= 0.0 && x <= 1.0;
  case RC_RANGE_EFFICIENCY:
    return x > 0.0 && x <= 1.0;
  case RC_RANGE_STEPS:
    return x >= 0.0 && x <= RC_MAX_STEPS && x == (double)(int)x;
  case RC_RANGE_SEA_WEIGHT:
    return x > 0.0 && x <= RC_SEA_WEIGHT_MAX;
  case RC_RANGE_SEA_FACTOR:
    return x > 0.0 && x <= RC_SEA_FACTOR_MAX;
  }
  return 0;
}

/* Non-zero when number x breaks a key's range or (when bounded) its limits
 * lo .. hi, with the message in buf: one wording for the parser and
 * rc_scenario_set_kind_key. */
static int value_problem(range_t range, int bounded, double lo, double hi, const char *unit,
                         double x, char *buf, size_t size) {
  if (!in_range(x, range)) {
    snprintf(buf, size, "value %g %s (unit %s)", x, range_text(range), unit);
    return 1;
  }
  if (bounded && (x > hi || (x != 0.0 && x < lo))) {
    snprintf(buf, size,
             "value %g outside the model's limits: must be %s%g to %g (unit %s; "
             "docs/scenario.md, Limits)",
             x, lo > 0.0 && range != RC_RANGE_POSITIVE && range != RC_RANGE_EFFICIENCY ? "0 or " : "",
             lo, hi, unit);
    return 1;
  }
  return 0;
}

static int is_list(const key_def_t *k) {
  return k->type == KEY_NUMBER ? k->max_len > 1 : k->type != KEY_KIND;
}

/* Whether a value on this key may continue on the next line: the lists. */
static int list_key(const char *section, const char *name) {
  if (strcmp(section, "maintenance") == 0) {
    return 1;
  }
  if (strcmp(section, "mission") == 0 || strcmp(section, "vessel") == 0 ||
      strcmp(section, "electrical") == 0) {
    return strcmp(name, "speeds_mps") == 0 || strcmp(name, "speeds_sd_mps") == 0 ||
           strcmp(name, "sea_state_weights") == 0 || strcmp(name, "sea_state_speed_factors") == 0 ||
           strcmp(name, "demands") == 0 || strcmp(name, "demands_sd") == 0 ||
           strcmp(name, "sea_state_demand_factors") == 0;
  }
  if (strcmp(section, "chain") == 0) {
    return 1; /* every key of [chain] is a list */
  }
  if (strcmp(section, "system") == 0) {
    return strcmp(name, "groups") == 0;
  }
  if (strcmp(section, "configurations") == 0) {
    return strcmp(name, "allowed") == 0 || strcmp(name, "forbidden") == 0;
  }
  return strcmp(name, "units") == 0 || strcmp(name, "vibration_speed_rpm") == 0 ||
         strcmp(name, "vibration_factor") == 0;
}

static int configuration_key(const char *section, const char *name) {
  return strcmp(section, "configurations") == 0 &&
         (strcmp(name, "allowed") == 0 || strcmp(name, "forbidden") == 0);
}

static void trim(char *s) {
  size_t start = strspn(s, " \t");
  size_t len = strlen(s + start);
  memmove(s, s + start, len + 1);
  while (len > 0 && (s[len - 1] == ' ' || s[len - 1] == '\t')) {
    s[--len] = '\0';
  }
}

/* inih strips an inline " ; comment" only on a key's own line, not on the
 * indented lines that continue it, so cut it here as inih would. */
static void clean_value(const char *raw, char value[VALUE_MAX]) {
  snprintf(value, VALUE_MAX, "%s", raw);
  for (char *c = value; *c; c++) { /* from the start: an empty value has no c[1] */
    if (c > value && *c == ';' && (c[-1] == ' ' || c[-1] == '\t')) {
      *c = '\0';
      break;
    }
  }
  trim(value);
}

/* Parse one number token: finite, fully consumed. */
static int parse_number(const char *token, double *out, const char **why) {
  if (token[0] == '\0') {
    *why = "empty value";
    return 0;
  }
  if (strlen(token) >= 64) {
    *why = "number too long";
    return 0;
  }
  char *stop = NULL;
  double x = strtod(token, &stop);
  if (stop == token || *stop != '\0') {
    *why = "not a number";
    return 0;
  }
  if (isnan(x) || (isinf(x) && strpbrk(token, "iI") != NULL)) {
    *why = "NaN and infinity are not allowed";
    return 0;
  }
  if (!isfinite(x)) {
    *why = "number too large";
    return 0;
  }
  *out = x;
  return 1;
}

/* Calls `item` for every comma-separated, trimmed entry of `value` (a line
 * of a list; a trailing ',' that continues it is not an entry). Empty
 * entries are refused. */
typedef int (*item_fn)(parse_ctx_t *ctx, const char *section, const char *name,
                       const char *item, void *data);

static int for_each_item(parse_ctx_t *ctx, const char *section, const char *name,
                         const char *value, item_fn item, void *data) {
  char buf[PENDING_MAX];
  snprintf(buf, sizeof buf, "%s", value);
  size_t len = strlen(buf);
  if (len > 0 && buf[len - 1] == ',') {
    buf[--len] = '\0';
    trim(buf);
    if (buf[0] == '\0') {
      return fail(ctx, RC_E_PARSE, section, name, "empty list entry in \"%s\"", value);
    }
  }
  char *p = buf;
  for (;;) {
    char *comma = strchr(p, ',');
    if (comma) {
      *comma = '\0';
    }
    trim(p);
    if (p[0] == '\0') {
      return fail(ctx, RC_E_PARSE, section, name, "empty list entry in \"%s\"", value);
    }
    if (!item(ctx, section, name, p, data)) {
      return 0;
    }
    if (!comma) {
      return 1;
    }
    p = comma + 1;
  }
}

/* A list of names (groups, units): appended to names[*count], at most max. */
typedef struct {
  char (*names)[RC_NAME_MAX];
  size_t *count;
  size_t max;
  const char *what; /* "groups", "units" */
  int groups;       /* group names: not a reserved section name */
} name_list_t;

static int name_item(parse_ctx_t *ctx, const char *section, const char *name, const char *item,
                     void *data) {
  name_list_t *list = data;
  if (!valid_name(item)) {
    return fail(ctx, RC_E_PARSE, section, name,
                "\"%s\" is not a valid name: 1 to %d letters, digits, '_' or '-'", item,
                RC_NAME_MAX - 1);
  }
  if (list->groups && is_reserved(item)) {
    return fail(ctx, RC_E_INVALID_ARG, section, name,
                "\"%s\" is the name of a scenario section; choose another group name", item);
  }
  for (size_t i = 0; i < *list->count; i++) {
    if (strcmp(list->names[i], item) == 0) {
      return fail(ctx, RC_E_INVALID_ARG, section, name, "\"%s\" is named twice", item);
    }
  }
  if (*list->count >= list->max) {
    return fail(ctx, RC_E_INVALID_ARG, section, name, "more than %zu %s", list->max,
                list->what);
  }
  snprintf(list->names[(*list->count)++], RC_NAME_MAX, "%s", item);
  return 1;
}

static int parse_names(parse_ctx_t *ctx, const char *section, const char *name,
                       const char *value, name_list_t *list) {
  if (value[0] == '\0') {
    return fail(ctx, RC_E_INVALID_ARG, section, name, "no %s given (1 to %zu needed)",
                list->what, list->max);
  }
  return for_each_item(ctx, section, name, value, name_item, list);
}

/* Numbers of one key, appended to dst[*count]. */
typedef struct {
  const key_def_t *k;
  void *base; /* the values go at base + k->offset */
  size_t *count;
  const char *value;
} number_list_t;

static int number_item(parse_ctx_t *ctx, const char *section, const char *name,
                       const char *item, void *data) {
  number_list_t *list = data;
  const key_def_t *k = list->k;
  const char *why = NULL;
  double x;
  if (*list->count >= k->max_len) {
    return fail(ctx, RC_E_INVALID_ARG, section, name, "more than %zu value%s", k->max_len,
                k->max_len == 1 ? "" : "s");
  }
  if (!parse_number(item, &x, &why)) {
    return fail(ctx, RC_E_PARSE, section, name, "%s in \"%s\"", why, list->value);
  }
  char problem[160];
  if (value_problem(k->range, k->bounded, k->lo, k->hi, k->info.unit, x, problem,
                    sizeof problem)) {
    return fail(ctx, RC_E_INVALID_ARG, section, name, "%s", problem);
  }
  write_double(list->base, k->offset + (*list->count)++ * sizeof(double), x);
  return 1;
}

/* A numeric key in `scope`, its values written at base + k->offset. */
static int parse_numbers(parse_ctx_t *ctx, const char *section, const char *name,
                         const char *value, int cont, const key_def_t *k, size_t scope,
                         void *base) {
  const size_t index = (size_t)(k - ctx->table.key);
  size_t *n = &ctx->given_len[scope][index];
  if (*n > 0 && !cont) {
    return fail(ctx, RC_E_PARSE, section, name, "key given twice");
  }
  if (*n == 0) {
    ctx->given_line[scope][index] = ctx->stream.line;
    if (value[0] == '\0') {
      return fail(ctx, RC_E_PARSE, section, name, "empty value");
    }
  }
  number_list_t list = {k, base, n, value};
  if (!is_list(k)) {
    /* A scalar: one number; "1, 2" is a list where none belongs. */
    if (strchr(value, ',') != NULL) {
      return fail(ctx, RC_E_INVALID_ARG, section, name, "more than 1 value");
    }
    return number_item(ctx, section, name, value, &list);
  }
  return for_each_item(ctx, section, name, value, number_item, &list);
}

/* A 1-based step "N" or range "N-M" into ctx->maintenance[unit]. */
static int step_item(parse_ctx_t *ctx, const char *section, const char *name, const char *item,
                     void *data) {
  const size_t unit = *(const size_t *)data;
  long lo = 0, hi = 0;
  char *end = NULL;
  if (!isdigit((unsigned char)item[0])) {
    return fail(ctx, RC_E_PARSE, section, name, "\"%s\": expected a step N or a range N-M",
                item);
  }
  lo = strtol(item, &end, 10);
  hi = lo;
  const char *p = end + strspn(end, " \t");
  if (*p == '-') {
    p += 1 + strspn(p + 1, " \t");
    if (!isdigit((unsigned char)*p)) {
      return fail(ctx, RC_E_PARSE, section, name, "\"%s\": expected a step N or a range N-M",
                  item);
    }
    hi = strtol(p, &end, 10);
    p = end;
  }
  if (*p != '\0') {
    return fail(ctx, RC_E_PARSE, section, name, "\"%s\": expected a step N or a range N-M",
                item);
  }
  if (lo < 1) {
    return fail(ctx, RC_E_INVALID_ARG, section, name,
                "step 0 is outside the mission: steps are numbered from 1");
  }
  if (hi > RC_MAX_STEPS) {
    return fail(ctx, RC_E_INVALID_ARG, section, name,
                "step %ld is past the last step (a mission has at most %d)", hi, RC_MAX_STEPS);
  }
  if (lo > hi) {
    return fail(ctx, RC_E_INVALID_ARG, section, name, "the range \"%s\" is empty", item);
  }
  for (long t = lo; t <= hi; t++) {
    ctx->maintenance[unit] |= (uint64_t)1 << (t - 1);
  }
  return 1;
}

/* A configuration name: every name in it must be a unit, then the system
 * parses it into subsets. */
static int configuration_item(parse_ctx_t *ctx, const char *section, const char *name,
                              const char *item, void *data) {
  (void)data;
  const rc_system_t *sys = &ctx->work.system;
  char unit[RC_NAME_MAX];
  for (const char *p = item; *p;) {
    p += strspn(p, " \t+/");
    size_t n = strcspn(p, " \t+/");
    if (n > 0 && n < RC_NAME_MAX) {
      memcpy(unit, p, n);
      unit[n] = '\0';
      if (valid_name(unit) && rc_system_find_unit(sys, unit) < 0) {
        return fail(ctx, RC_E_INVALID_ARG, section, name,
                    "unknown unit \"%s\" in configuration \"%s\"", unit, item);
      }
    }
    p += n;
  }
  rc_configuration_t cfg;
  const char *why = NULL;
  if (rc_system_configuration_subsets(sys, item, &cfg, &why) != RC_OK) {
    return fail(ctx, RC_E_INVALID_ARG, section, name, "configuration \"%s\": %s", item,
                why ? why : "malformed");
  }
  if (ctx->listed_count >= RC_MAX_CONFIGURATIONS) {
    return fail(ctx, RC_E_INVALID_ARG, section, name, "more than %d configurations listed",
                RC_MAX_CONFIGURATIONS);
  }
  ctx->listed[ctx->listed_count++] = cfg;
  return 1;
}

/* allowed / forbidden: one list, continued after ',', '+' or '/'. */
static int parse_configurations(parse_ctx_t *ctx, const char *section, const char *name,
                                const char *value, int cont) {
  const int allowed = strcmp(name, "allowed") == 0;
  int *line = allowed ? &ctx->allowed_line : &ctx->forbidden_line;
  const int other = allowed ? ctx->forbidden_line : ctx->allowed_line;
  if (*line && !cont) {
    return fail(ctx, RC_E_PARSE, section, name, "key given twice");
  }
  if (!*line) {
    if (other) {
      return fail(ctx, RC_E_INVALID_ARG, section, name,
                  "give either allowed or forbidden configurations, not both");
    }
    *line = ctx->stream.line;
    if (value[0] == '\0') {
      return fail(ctx, RC_E_INVALID_ARG, section, name, "no configuration given");
    }
  }
  /* pending (shorter than RC_CONFIGURATION_NAME_MAX) + this line's value */
  char text[PENDING_MAX];
  const size_t kept = strlen(ctx->pending), more = strlen(value);
  assert(kept + more < sizeof text);
  memcpy(text, ctx->pending, kept);
  memcpy(text + kept, value, more + 1);
  ctx->pending[0] = '\0';
  const size_t len = strlen(text);
  if (len > 0 && (text[len - 1] == '+' || text[len - 1] == '/')) {
    /* The last name goes on: keep it for the next line. */
    char *last = strrchr(text, ',');
    char *start = last ? last + 1 : text;
    start += strspn(start, " \t");
    if (strlen(start) >= RC_CONFIGURATION_NAME_MAX) {
      return fail(ctx, RC_E_PARSE, section, name, "configuration name too long");
    }
    snprintf(ctx->pending, sizeof ctx->pending, "%s", start);
    if (last == NULL) {
      return 1;
    }
    last[1] = '\0'; /* the entries before it end with ',' */
  }
  return for_each_item(ctx, section, name, text, configuration_item, NULL);
}

/* The reference's chain shape (shaft fed by electrical, both kW): the
 * one whose electrical stage [electrical] sets, and that the dump writes
 * as [electrical] rather than [chain]. */
static int reference_chain(const rc_system_t *sys) {
  return sys->stages == 2 && strcmp(sys->stage[0].name, "shaft") == 0 &&
         strcmp(sys->stage[0].unit, "kW") == 0 && sys->stage[0].load == 0.0 &&
         strcmp(sys->stage[1].name, "electrical") == 0 && strcmp(sys->stage[1].unit, "kW") == 0;
}

/* --- Pass 1: [chain] and [system] --- */

enum { CHAIN_STAGES, CHAIN_UNITS, CHAIN_EFFICIENCIES, CHAIN_LOADS, CHAIN_KEYS };
static const char *const chain_keys[CHAIN_KEYS] = {"stages", "units", "efficiencies", "loads"};

/* A unit's text: 1 to 15 printable characters, none of them a space, a
 * separator or an INI character ("kW", "m^3/h", "L/s"). */
static int valid_unit_text(const char *s) {
  size_t n = 0;
  for (; s[n]; n++) {
    if (!isgraph((unsigned char)s[n]) || strchr(",;=[]#\"", s[n]) != NULL) {
      return 0;
    }
  }
  return n > 0 && n < RC_STAGE_UNIT_MAX;
}

static int chain_item(parse_ctx_t *ctx, const char *section, const char *name, const char *item,
                      void *data) {
  const size_t key = *(const size_t *)data;
  size_t *n = &ctx->chain_count[key];
  if (*n >= RC_MAX_STAGES) {
    return fail(ctx, RC_E_INVALID_ARG, section, name, "more than %d stages", RC_MAX_STAGES);
  }
  const char *why = NULL;
  double x = 0.0;
  if (key == CHAIN_STAGES) {
    if (!valid_name(item)) {
      return fail(ctx, RC_E_PARSE, section, name,
                  "\"%s\" is not a valid stage name: 1 to %d letters, digits, '_' or '-'", item,
                  RC_NAME_MAX - 1);
    }
    for (size_t k = 0; k < *n; k++) {
      if (strcmp(ctx->stage_name[k], item) == 0) {
        return fail(ctx, RC_E_INVALID_ARG, section, name, "\"%s\" is named twice", item);
      }
    }
    snprintf(ctx->stage_name[*n], RC_NAME_MAX, "%s", item);
  } else if (key == CHAIN_UNITS) {
    if (!valid_unit_text(item)) {
      return fail(ctx, RC_E_PARSE, section, name,
                  "\"%s\" is not a unit: 1 to %d characters without spaces or , ; = [ ] #",
                  item, RC_STAGE_UNIT_MAX - 1);
    }
    snprintf(ctx->stage_unit[*n], RC_STAGE_UNIT_MAX, "%s", item);
  } else if (!parse_number(item, &x, &why)) {
    return fail(ctx, RC_E_PARSE, section, name, "\"%s\": %s", item, why);
  } else if (key == CHAIN_EFFICIENCIES ? !(x > 0.0 && x <= 1.0) : !(x >= 0.0 && x <= 1e12)) {
    return fail(ctx, RC_E_INVALID_ARG, section, name, "%s: must be %s", item,
                key == CHAIN_EFFICIENCIES ? "in (0, 1]" : "0 to 1e12");
  } else {
    ctx->stage_number[key - CHAIN_EFFICIENCIES][*n] = x;
  }
  (*n)++;
  return 1;
}

static int pass_chain(parse_ctx_t *ctx, const char *section, const char *name,
                      const char *value, int cont) {
  size_t key = 0;
  while (key < CHAIN_KEYS && strcmp(chain_keys[key], name) != 0) {
    key++;
  }
  if (key == CHAIN_KEYS) {
    return fail(ctx, RC_E_UNKNOWN_KEY, section, name,
                "unknown key ([chain] has stages, units, efficiencies and loads)");
  }
  if (ctx->chain_line[key] && !cont) {
    return fail(ctx, RC_E_PARSE, section, name, "key given twice");
  }
  if (!ctx->chain_line[key]) {
    ctx->chain_line[key] = ctx->stream.line;
    if (value[0] == '\0') {
      return fail(ctx, RC_E_PARSE, section, name, "empty value");
    }
  }
  return for_each_item(ctx, section, name, value, chain_item, &key);
}

/* After pass 1: a chain the text describes replaces the base's. Every list
 * has one entry per stage; units must be given, efficiencies default to 1
 * and loads to 0; the first stage is the mission's, its efficiency 1. */
static int build_chain(parse_ctx_t *ctx) {
  if (!ctx->chain_line[CHAIN_STAGES] && ctx->electrical_line &&
      !reference_chain(&ctx->work.system)) {
    /* [electrical] belongs to the reference chain: a text that sets it on a
     * base of another chain describes that chain (a dump is read the same
     * whatever the base it is read onto) */
    rc_system_reference_chain(&ctx->work.system);
  }
  if (!ctx->chain_line[CHAIN_STAGES]) {
    for (size_t key = 1; key < CHAIN_KEYS; key++) {
      if (ctx->chain_line[key]) {
        return fail_at(ctx, ctx->chain_line[key], RC_E_INVALID_ARG, "chain", chain_keys[key],
                       "[chain] describes a chain anew: give its stages = NAME, ... too");
      }
    }
    return 1;
  }
  const size_t n = ctx->chain_count[CHAIN_STAGES];
  if (!ctx->chain_line[CHAIN_UNITS]) {
    return fail_at(ctx, ctx->chain_line[CHAIN_STAGES], RC_E_INVALID_ARG, "chain", "units",
                   "each stage needs its unit: units = kW, ... (one per stage)");
  }
  for (size_t key = 1; key < CHAIN_KEYS; key++) {
    if (ctx->chain_line[key] && ctx->chain_count[key] != n) {
      char message[96];
      snprintf(message, sizeof message, "%zu values for %zu stages: give one per stage",
               ctx->chain_count[key], n);
      return fail_at(ctx, ctx->chain_line[key], RC_E_INVALID_ARG, "chain", chain_keys[key],
                     message);
    }
  }
  rc_system_t *sys = &ctx->work.system;
  memset(sys->stage, 0, sizeof sys->stage);
  sys->stages = n;
  for (size_t k = 0; k < n; k++) {
    rc_stage_t *st = &sys->stage[k];
    snprintf(st->name, sizeof st->name, "%s", ctx->stage_name[k]);
    snprintf(st->unit, sizeof st->unit, "%s", ctx->stage_unit[k]);
    st->efficiency = ctx->chain_line[CHAIN_EFFICIENCIES] ? ctx->stage_number[0][k] : 1.0;
    st->load = ctx->chain_line[CHAIN_LOADS] ? ctx->stage_number[1][k] : 0.0;
  }
  if (sys->stage[0].efficiency != 1.0) {
    return fail_at(ctx, ctx->chain_line[CHAIN_EFFICIENCIES], RC_E_INVALID_ARG, "chain",
                   "efficiencies",
                   "the first stage is the mission's: nothing converts into it, its efficiency "
                   "is 1");
  }
  return 1;
}

static int pass_system(parse_ctx_t *ctx, const char *section, const char *name,
                       const char *value, int cont) {
  if (strcmp(section, "chain") == 0) {
    return pass_chain(ctx, section, name, value, cont);
  }
  if (strcmp(section, "electrical") == 0 && !ctx->electrical_line) {
    ctx->electrical_line = ctx->stream.line; /* the reference chain's: build_chain */
  }
  if (strcmp(section, "system") != 0) {
    return 1;
  }
  if (strcmp(name, "max_switches") == 0) {
    return 1; /* a number, read in pass 3 */
  }
  if (strcmp(name, "groups") != 0) {
    return fail(ctx, RC_E_UNKNOWN_KEY, section, name,
                "unknown key ([system] has groups and max_switches)");
  }
  if (ctx->groups_line && !cont) {
    return fail(ctx, RC_E_PARSE, section, name, "key given twice");
  }
  if (!ctx->groups_line) {
    ctx->groups_line = ctx->stream.line;
  }
  name_list_t list = {ctx->group_name, &ctx->groups, RC_MAX_GROUPS, "groups", 1};
  return parse_names(ctx, section, name, value, &list);
}

/* --- Pass 2: each group's kind and units --- */

static int plan_groups(const parse_ctx_t *ctx) {
  return ctx->groups_line ? (int)ctx->groups : (int)ctx->base->system.groups;
}

static const char *plan_group_name(const parse_ctx_t *ctx, size_t g) {
  return ctx->groups_line ? ctx->group_name[g] : ctx->base->system.group[g].name;
}

static int plan_find_group(const parse_ctx_t *ctx, const char *name) {
  for (int g = 0; g < plan_groups(ctx); g++) {
    if (strcmp(plan_group_name(ctx, (size_t)g), name) == 0) {
      return g;
    }
  }
  return -1;
}

/* "boost_leak, eccentricity": the kinds a text may name. */
static void kind_names(const key_table_t *t, char *buf, size_t size) {
  size_t len = 0;
  buf[0] = '\0';
  for (size_t i = 0; i < t->kinds && len < size; i++) {
    len += (size_t)snprintf(buf + len, size - len, "%s%s", i ? ", " : "", t->kind[i]->name);
  }
}

static int pass_groups(parse_ctx_t *ctx, const char *section, const char *name,
                       const char *value, int cont) {
  const int g = plan_find_group(ctx, section);
  if (g < 0) {
    return 1;
  }
  if (strcmp(name, "kind") == 0) {
    if (ctx->kind_line[g]) {
      return fail(ctx, RC_E_PARSE, section, name, "key given twice");
    }
    ctx->kind_line[g] = ctx->stream.line;
    for (size_t i = 0; i < ctx->table.kinds; i++) {
      if (strcmp(ctx->table.kind[i]->name, value) == 0) {
        ctx->kind[g] = ctx->table.kind[i];
        return 1;
      }
    }
    char known[RC_KINDS_MAX * RC_KIND_NAME_MAX];
    kind_names(&ctx->table, known, sizeof known);
    return fail(ctx, RC_E_INVALID_ARG, section, name, "unknown kind \"%s\": one of %s", value,
                known);
  }
  if (strcmp(name, "delivers") == 0) {
    if (ctx->delivers_line[g]) {
      return fail(ctx, RC_E_PARSE, section, name, "key given twice");
    }
    ctx->delivers_line[g] = ctx->stream.line;
    if (!valid_name(value)) {
      return fail(ctx, RC_E_PARSE, section, name, "\"%s\" is not a stage name", value);
    }
    snprintf(ctx->delivers[g], RC_NAME_MAX, "%.*s", RC_NAME_MAX - 1, value);
    return 1;
  }
  if (strcmp(name, "units") == 0) {
    if (ctx->units_line[g] && !cont) {
      return fail(ctx, RC_E_PARSE, section, name, "key given twice");
    }
    if (!ctx->units_line[g]) {
      ctx->units_line[g] = ctx->stream.line;
    }
    name_list_t list = {ctx->unit_name[g], &ctx->units[g], RC_MAX_GROUP_UNITS, "units", 0};
    return parse_names(ctx, section, name, value, &list);
  }
  return 1;
}

/* Group g's stage: the one its `delivers` (given, kept or its kind's)
 * names in the chain, carrying the unit its kind's capacity is in. */
static int resolve_stage(parse_ctx_t *ctx, size_t g, size_t *out) {
  const rc_system_t *sys = &ctx->work.system;
  const char *group = plan_group_name(ctx, g);
  const int line = ctx->delivers_line[g] > 0 ? ctx->delivers_line[g]
                   : ctx->kind_line[g]       ? ctx->kind_line[g]
                                             : ctx->groups_line;
  const int k = rc_system_find_stage(sys, ctx->delivers[g]);
  char message[200];
  if (k < 0) {
    char known[RC_MAX_STAGES * (RC_NAME_MAX + 2)] = "";
    for (size_t i = 0; i < sys->stages; i++) {
      strcat(strcat(known, i ? ", " : ""), sys->stage[i].name);
    }
    snprintf(message, sizeof message,
             /* at most 198 characters: the error report's message holds 199 */
             "group delivers \"%s\"%s; the chain has no such stage (it has %s): set "
             "delivers = or add it to [chain] stages",
             ctx->delivers[g],
             ctx->delivers_line[g] > 0   ? ""
             : ctx->delivers_line[g] < 0 ? " (as before)"
                                         : " (its kind's)",
             known);
    return fail_at(ctx, line, RC_E_INVALID_ARG, group, "delivers", message);
  }
  const rc_kind_t *kind = ctx->kind[g];
  if (strcmp(kind->capacity_unit, sys->stage[k].unit) != 0) {
    snprintf(message, sizeof message,
             "kind %s delivers %s but stage %s carries %s: choose a stage of that unit",
             kind->name, kind->capacity_unit, sys->stage[k].name, sys->stage[k].unit);
    return fail_at(ctx, line, RC_E_INVALID_ARG, group, "delivers", message);
  }
  *out = (size_t)k;
  return 1;
}

/* After pass 2: the system's structure, laid out when described anew. */
static int build_structure(parse_ctx_t *ctx) {
  const rc_system_t *base = &ctx->base->system;
  const size_t groups = (size_t)plan_groups(ctx);
  int fresh[RC_MAX_GROUPS] = {0};
  int any_fresh = ctx->groups_line != 0;
  int last_line = ctx->groups_line;
  for (size_t g = 0; g < groups; g++) {
    const char *name = plan_group_name(ctx, g);
    if (ctx->groups_line && (!ctx->kind_line[g] || !ctx->units_line[g])) {
      char message[160];
      snprintf(message, sizeof message,
               "group \"%s\" of [system] groups needs %s in its section [%s]", name,
               !ctx->kind_line[g] ? "kind = NAME (docs/kinds.md)" : "units = NAME, ...",
               name);
      return fail_at(ctx, ctx->groups_line, RC_E_INVALID_ARG, name,
                     !ctx->kind_line[g] ? "kind" : "units", message);
    }
    if (!ctx->groups_line) {
      if (!ctx->kind_line[g]) {
        ctx->kind[g] = base->group[g].kind;
      }
      if (!ctx->delivers_line[g] && !ctx->kind_line[g]) {
        snprintf(ctx->delivers[g], RC_NAME_MAX, "%s", base->stage[base->group[g].stage].name);
        ctx->delivers_line[g] = -1; /* kept from the base */
      }
      if (!ctx->units_line[g]) {
        ctx->units[g] = base->group[g].units;
        for (size_t k = 0; k < base->group[g].units; k++) {
          snprintf(ctx->unit_name[g][k], RC_NAME_MAX, "%s",
                   base->unit[base->group[g].first_unit + k].name);
        }
      }
    }
    if (ctx->delivers_line[g] == 0) { /* not given: the kind's */
      snprintf(ctx->delivers[g], RC_NAME_MAX, "%s", ctx->kind[g]->delivers);
    }
    fresh[g] = ctx->groups_line || ctx->kind_line[g] || ctx->units_line[g];
    any_fresh |= fresh[g];
    last_line = ctx->units_line[g] > last_line ? ctx->units_line[g] : last_line;
  }
  /* Unit names are unique over the system. */
  size_t total = 0;
  for (size_t g = 0; g < groups; g++) {
    for (size_t k = 0; k < ctx->units[g]; k++) {
      for (size_t h = 0; h <= g; h++) {
        for (size_t j = 0; j < (h == g ? k : ctx->units[h]); j++) {
          if (strcmp(ctx->unit_name[g][k], ctx->unit_name[h][j]) == 0) {
            char message[120];
            snprintf(message, sizeof message, "unit \"%s\" is also a unit of group \"%s\"",
                     ctx->unit_name[g][k], plan_group_name(ctx, h));
            const int line = ctx->units_line[g] ? ctx->units_line[g] : ctx->units_line[h];
            return fail_at(ctx, line, RC_E_INVALID_ARG,
                           plan_group_name(ctx, ctx->units_line[g] ? g : h), "units", message);
          }
        }
      }
    }
    total += ctx->units[g];
    if (total > RC_MAX_UNITS) {
      char message[80];
      snprintf(message, sizeof message, "more than %d units in all", RC_MAX_UNITS);
      return fail_at(ctx, ctx->units_line[g] ? ctx->units_line[g] : ctx->groups_line,
                     RC_E_INVALID_ARG, plan_group_name(ctx, g), "units", message);
    }
  }
  size_t stage[RC_MAX_GROUPS];
  for (size_t g = 0; g < groups; g++) {
    if (!resolve_stage(ctx, g, &stage[g])) {
      return 0;
    }
  }
  if (!any_fresh) {
    for (size_t g = 0; g < groups; g++) { /* a stage alone changes no layout */
      ctx->work.system.group[g].stage = stage[g];
    }
    return 1; /* the base's structure, configurations and maintenance */
  }
  rc_system_t *sys = &ctx->work.system;
  rc_stage_t chain[RC_MAX_STAGES];
  const size_t stages = sys->stages;
  memcpy(chain, sys->stage, sizeof chain);
  memset(sys, 0, sizeof *sys);
  sys->stages = stages;
  memcpy(sys->stage, chain, sizeof chain);
  sys->groups = groups;
  size_t u = 0;
  for (size_t g = 0; g < groups; g++) {
    snprintf(sys->group[g].name, RC_NAME_MAX, "%s", plan_group_name(ctx, g));
    sys->group[g].kind = ctx->kind[g];
    sys->group[g].stage = stage[g];
    sys->group[g].units = ctx->units[g];
    sys->group[g].first_unit = u;
    for (size_t k = 0; k < ctx->units[g]; k++, u++) {
      const int old = rc_system_find_unit(base, ctx->unit_name[g][k]);
      const int keep = !(ctx->groups_line || ctx->kind_line[g] || ctx->units_line[g]) && old >= 0;
      if (keep) {
        sys->unit[u] = base->unit[old];
      } else {
        rc_system_unit_defaults(&sys->unit[u], ctx->kind[g], ctx->unit_name[g][k]);
      }
      sys->unit[u].group = g;
    }
  }
  sys->units = u;
  size_t combinations = 1, last_group = 0;
  for (size_t g = 0; g < groups; g++) {
    combinations *= ((size_t)1 << ctx->units[g]) - 1;
    last_group = ctx->units_line[g] >= ctx->units_line[last_group] ? g : last_group;
  }
  if (combinations > RC_MAX_CONFIGURATIONS) {
    char message[120];
    snprintf(message, sizeof message, "%zu configurations, more than the %d a system may have",
             combinations, RC_MAX_CONFIGURATIONS);
    return fail_at(ctx, last_line, RC_E_INVALID_ARG, plan_group_name(ctx, last_group), "units",
                   message);
  }
  const char *why = NULL;
  if (rc_system_layout(sys, &why) != RC_OK) {
    return fail_at(ctx, last_line, RC_E_INVALID_ARG, ctx->groups_line ? "system" : "",
                   ctx->groups_line ? "groups" : "", why ? why : "the system cannot be laid out");
  }
  ctx->relaid = 1;
  return 1;
}

/* --- Pass 3: values --- */

static const key_def_t *find_fixed_key(const key_table_t *t, const char *section,
                                       const char *name, int *known) {
  *known = 0;
  for (size_t i = 0; i < t->count; i++) {
    const key_def_t *k = &t->key[i];
    if (k->kind == NO_KIND && k->type == KEY_NUMBER && strcmp(k->info.section, section) == 0) {
      *known = 1;
      if (strcmp(k->info.key, name) == 0) {
        return k;
      }
    }
  }
  return NULL;
}

/* A key of a group or unit section of this kind: a model number, or kind /
 * units / delivers. *other_kind: the name is a key of another kind. */
static const key_def_t *find_model_key(const key_table_t *t, const rc_kind_t *kind,
                                       const char *name, int *other_kind) {
  *other_kind = 0;
  const int want = kind_index(t, kind);
  for (size_t i = 0; i < t->count; i++) {
    const key_def_t *k = &t->key[i];
    if (k->kind == NO_KIND || strcmp(k->info.key, name) != 0) {
      continue;
    }
    if (k->kind == want) {
      return k;
    }
    *other_kind = 1;
  }
  return NULL;
}

static int model_value(parse_ctx_t *ctx, const char *section, const char *name,
                       const char *value, int cont, size_t g, int unit) {
  const rc_kind_t *kind = ctx->work.system.group[g].kind;
  int other_kind = 0;
  const key_def_t *k = find_model_key(&ctx->table, kind, name, &other_kind);
  if (k == NULL) {
    return fail(ctx, RC_E_UNKNOWN_KEY, section, name,
                other_kind ? "not a key of kind %s (it belongs to another kind)"
                           : "unknown key for a group of kind %s",
                kind->name);
  }
  if (k->type != KEY_NUMBER) {
    /* kind, units and delivers, read in pass 2; a unit section may not set them */
    if (unit >= 0) {
      return fail(ctx, RC_E_INVALID_ARG, section, name,
                  "%s belongs to the group: set it in [%s]", name,
                  ctx->work.system.group[g].name);
    }
    return 1;
  }
  if (unit >= 0 && k->group_only) {
    return fail(ctx, RC_E_INVALID_ARG, section, name,
                "%s is group-wide: set it in [%s], not in a unit section", name,
                ctx->work.system.group[g].name);
  }
  const size_t scope = unit >= 0 ? SCOPE_UNIT((size_t)unit) : SCOPE_GROUP(g);
  return parse_numbers(ctx, section, name, value, cont, k, scope, &ctx->scratch[scope]);
}

static int pass_values(parse_ctx_t *ctx, const char *section, const char *name,
                       const char *value, int cont) {
  rc_system_t *sys = &ctx->work.system;
  if ((strcmp(section, "system") == 0 && strcmp(name, "max_switches") != 0) ||
      strcmp(section, "chain") == 0) {
    return 1; /* pass 1 */
  }
  /* a [chain] in the text describes the chain anew, even of the reference's shape: its
   * efficiencies and loads are the chain's, [electrical] would give them twice */
  if (strcmp(section, "electrical") == 0 &&
      (ctx->chain_line[CHAIN_STAGES] || !reference_chain(sys))) {
    return fail(ctx, RC_E_INVALID_ARG, section, name,
                "[electrical] sets the reference chain's electrical stage; this chain is "
                "described in [chain]: set its efficiencies and loads there");
  }
  if (strcmp(section, "priors") == 0 || strcmp(section, "initial") == 0) {
    return fail(ctx, RC_E_UNKNOWN_KEY, section, name,
                "the [%s] section is gone: %s keys now go in each group's section "
                "(e.g. [engine] %s) or a unit's ([motor.M2]); see docs/system.md",
                section, strcmp(section, "priors") == 0 ? "prior" : "initial-state",
                strcmp(section, "priors") == 0 ? "c_p_mean" : "leak_area_m2");
  }
  if (strcmp(section, "configurations") == 0) {
    if (!configuration_key(section, name)) {
      return fail(ctx, RC_E_UNKNOWN_KEY, section, name,
                  "unknown key ([configurations] has allowed or forbidden)");
    }
    return parse_configurations(ctx, section, name, value, cont);
  }
  if (strcmp(section, "maintenance") == 0) {
    const int u = rc_system_find_unit(sys, name);
    if (u < 0) {
      return fail(ctx, RC_E_INVALID_ARG, section, name, "no unit named \"%s\"", name);
    }
    if (ctx->maintenance_line[u] && !cont) {
      return fail(ctx, RC_E_PARSE, section, name, "key given twice");
    }
    if (!ctx->maintenance_line[u]) {
      ctx->maintenance_line[u] = ctx->stream.line;
      if (value[0] == '\0') {
        return fail(ctx, RC_E_PARSE, section, name, "empty value");
      }
    }
    size_t unit = (size_t)u;
    return for_each_item(ctx, section, name, value, step_item, &unit);
  }
  int known = 0;
  const key_def_t *k = find_fixed_key(&ctx->table, section, name, &known);
  if (k != NULL) {
    return parse_numbers(ctx, section, name, value, cont, k, SCOPE_FIXED, &ctx->work);
  }
  if (known) {
    return fail(ctx, RC_E_UNKNOWN_KEY, section, name, "unknown key");
  }
  const int g = rc_system_find_group(sys, section);
  if (g >= 0) {
    return model_value(ctx, section, name, value, cont, (size_t)g, -1);
  }
  const char *dot = strchr(section, '.');
  if (dot != NULL) {
    char group[64];
    snprintf(group, sizeof group, "%.*s", (int)(dot - section), section);
    const int gg = rc_system_find_group(sys, group);
    if (gg >= 0) {
      const int u = rc_system_find_unit(sys, dot + 1);
      if (u < 0 || sys->unit[u].group != (size_t)gg) {
        return fail(ctx, RC_E_INVALID_ARG, section, name, "group \"%s\" has no unit \"%s\"",
                    group, dot + 1);
      }
      return model_value(ctx, section, name, value, cont, (size_t)gg, u);
    }
  }
  return fail(ctx, RC_E_UNKNOWN_KEY, section, name,
              section[0] ? "unknown section (not a fixed section, a group of [system] groups "
                           "or a unit section [group.UNIT])"
                         : "key outside a section");
}

static int ini_handler_fn(void *user, const char *section, const char *name, const char *raw) {
  parse_ctx_t *ctx = user;
  if (ctx->failed) {
    return 1; /* keep the first error only; inih reports its line */
  }
  char value[VALUE_MAX];
  clean_value(raw, value);
  const int cont = ctx->continuing && strcmp(section, ctx->cont_section) == 0 &&
                   strcmp(name, ctx->cont_name) == 0;
  if (ctx->continuing && !cont) {
    return fail(ctx, RC_E_PARSE, section, name,
                "the list before this line ends with ',' but does not continue");
  }
  snprintf(ctx->cont_section, sizeof ctx->cont_section, "%s", section);
  snprintf(ctx->cont_name, sizeof ctx->cont_name, "%s", name);
  const size_t len = strlen(value);
  const char last = len ? value[len - 1] : '\0';
  ctx->cont_char = last;
  ctx->continuing = list_key(section, name) &&
                    (last == ',' || (configuration_key(section, name) &&
                                     (last == '+' || last == '/')));
  switch (ctx->pass) {
  case PASS_SYSTEM:
    return pass_system(ctx, section, name, value, cont);
  case PASS_GROUPS:
    return pass_groups(ctx, section, name, value, cont);
  default:
    return pass_values(ctx, section, name, value, cont);
  }
}

/* inih (as built by Debian) cuts lines at ini_max_line; a cut line would be
 * misread, so reject long lines first with a clear message. */
static int check_line_lengths(const char *text, rc_scenario_error_t *err) {
  const size_t max_len = (size_t)ini_max_line - 3; /* '\r', '\n' and '\0' */
  int line = 1;
  size_t len = 0;
  for (const char *p = text; *p; p++) {
    if (*p == '\n') {
      line++, len = 0;
    } else if (++len > max_len) {
      set_error(err, line, "", "",
                "line longer than %zu characters; continue a list on an indented next line "
                "after a trailing ','",
                max_len);
      return 0;
    }
  }
  return 1;
}

static int run_pass(parse_ctx_t *ctx, const char *text, int pass) {
  ctx->pass = pass;
  ctx->stream.next = text;
  ctx->stream.line = 0;
  ctx->continuing = 0;
  ctx->cont_section[0] = ctx->cont_name[0] = '\0';
  const int line = ini_parse_stream(read_line, &ctx->stream, ini_handler_fn, ctx);
  if (line != 0) {
    /* inih returns the first error's line: ours, or a syntax error before it */
    if (!(ctx->failed && line == ctx->error.line)) {
      set_error(&ctx->error, line, "", "",
                "syntax error: expected '[section]', 'key = value' or a comment");
      ctx->status = RC_E_PARSE;
      ctx->failed = 1;
    }
    return 0;
  }
  if (ctx->continuing) {
    set_error(&ctx->error, 0, ctx->cont_section, ctx->cont_name, "the list ends with '%c'",
              ctx->cont_char);
    ctx->status = RC_E_PARSE;
    ctx->failed = 1;
    return 0;
  }
  return !ctx->failed;
}

/* Copy one key's values given in `scope` into the unit. */
static void apply_values(parse_ctx_t *ctx, size_t scope, size_t index, rc_unit_t *unit) {
  const key_def_t *k = &ctx->table.key[index];
  const size_t n = ctx->given_len[scope][index];
  memcpy((char *)unit + k->offset, (const char *)&ctx->scratch[scope] + k->offset,
         n * sizeof(double));
  for (size_t i = n; i < k->max_len; i++) {
    write_double(unit, k->offset + i * sizeof(double), 0.0); /* no stale rows behind */
  }
}

static size_t key_index(const key_table_t *t, const char *section, const char *name) {
  for (size_t i = 0; i < t->count; i++) {
    if (strcmp(t->key[i].info.section, section) == 0 && strcmp(t->key[i].info.key, name) == 0) {
      return i;
    }
  }
  assert(0 && "a key of the table");
  return 0;
}

/* What was given for one list key of a unit: its length, line and layer
 * (0 not given, 1 the group section, 2 the unit section). */
typedef struct {
  size_t index, len;
  int line;
  size_t layer;
} given_list_t;

/* Lists that share a length (a table's columns) must be given alike; the
 * error names the more specific of two that differ (the later when equal). */
static int lists_agree(parse_ctx_t *ctx, size_t u, const given_list_t *a,
                       const given_list_t *b) {
  if (a->len == b->len) {
    return 1;
  }
  const rc_system_t *sys = &ctx->work.system;
  const given_list_t *which =
      b->layer > a->layer || (b->layer == a->layer && b->line > a->line) ? b : a;
  const given_list_t *other = which == a ? b : a;
  char section[48];
  if (which->layer == 2) {
    unit_section(sys, u, section, sizeof section);
  } else {
    snprintf(section, sizeof section, "%s", sys->group[sys->unit[u].group].name);
  }
  char message[160];
  snprintf(message, sizeof message,
           "%zu values, but %s has %zu; the two lists must have the same length", which->len,
           ctx->table.key[other->index].info.key, other->len);
  return fail_at(ctx, which->line, RC_E_INVALID_ARG, section,
                 ctx->table.key[which->index].info.key, message);
}

/* One unit's values: the group section's, then the unit section's; then
 * each list's length, checked against the lists that share it. */
static int compose_unit(parse_ctx_t *ctx, size_t u) {
  rc_unit_t *unit = &ctx->work.system.unit[u];
  const size_t g = unit->group;
  const key_table_t *t = &ctx->table;
  const int kind = kind_index(t, ctx->work.system.group[g].kind);
  const size_t layers[2] = {SCOPE_GROUP(g), SCOPE_UNIT(u)};
  given_list_t list[RC_KIND_MAX_KEYS];
  size_t lists = 0;
  for (size_t i = 0; i < t->count; i++) {
    const key_def_t *k = &t->key[i];
    if (k->kind != kind || k->type != KEY_NUMBER) {
      continue;
    }
    given_list_t *l = NULL;
    if (k->count_offset != NO_COUNT && lists < RC_KIND_MAX_KEYS) {
      l = &list[lists++];
      *l = (given_list_t){i, read_size(unit, k->count_offset), 0, 0};
    }
    for (size_t layer = 0; layer < 2; layer++) {
      if (ctx->given_len[layers[layer]][i] == 0) {
        continue;
      }
      apply_values(ctx, layers[layer], i, unit);
      if (l != NULL) {
        *l = (given_list_t){i, ctx->given_len[layers[layer]][i],
                            ctx->given_line[layers[layer]][i], layer + 1};
      }
    }
  }
  for (size_t a = 0; a < lists; a++) {
    for (size_t b = a + 1; b < lists; b++) {
      if (t->key[list[a].index].count_offset == t->key[list[b].index].count_offset &&
          !lists_agree(ctx, u, &list[a], &list[b])) {
        return 0;
      }
    }
  }
  for (size_t a = 0; a < lists; a++) {
    write_size(unit, t->key[list[a].index].count_offset, list[a].len);
  }
  return 1;
}

/* After pass 3: the values given, onto the work scenario. */
static int compose(parse_ctx_t *ctx) {
  rc_scenario_t *s = &ctx->work;
  rc_system_t *sys = &s->system;
  /* Fixed lists: their length. */
  const key_table_t *t = &ctx->table;
  for (size_t i = 0; i < t->count; i++) {
    if (t->key[i].kind == NO_KIND && t->key[i].count_offset != NO_COUNT &&
        ctx->given_len[SCOPE_FIXED][i] > 0) {
      write_size(s, t->key[i].count_offset, ctx->given_len[SCOPE_FIXED][i]);
    }
  }
  for (size_t u = 0; u < sys->units; u++) {
    if (!compose_unit(ctx, u)) {
      return 0;
    }
  }
  /* Configurations. */
  if (ctx->allowed_line || ctx->forbidden_line) {
    const int allowed = ctx->allowed_line != 0;
    if (!ctx->relaid) {
      uint64_t maintenance[RC_MAX_UNITS];
      memcpy(maintenance, sys->maintenance, sizeof maintenance);
      const char *why = NULL;
      rc_status_t st = rc_system_layout(sys, &why);
      assert(st == RC_OK); /* the base's structure was laid out before */
      (void)st;
      memcpy(sys->maintenance, maintenance, sizeof maintenance);
    }
    unsigned char keep[RC_MAX_CONFIGURATIONS];
    memset(keep, allowed ? 0 : 1, sizeof keep);
    for (size_t i = 0; i < ctx->listed_count; i++) {
      const int c = rc_system_configuration_index(sys, &ctx->listed[i]);
      if (c >= 0) {
        keep[c] = (unsigned char)allowed;
      }
    }
    if (rc_system_restrict(sys, keep) != RC_OK) {
      return fail_at(ctx, allowed ? ctx->allowed_line : ctx->forbidden_line, RC_E_INVALID_ARG,
                     "configurations", allowed ? "allowed" : "forbidden",
                     "no configuration is left");
    }
    memset(&sys->configuration[sys->configurations], 0,
           (RC_MAX_CONFIGURATIONS - sys->configurations) * sizeof sys->configuration[0]);
  }
  for (size_t u = 0; u < sys->units; u++) {
    if (ctx->maintenance_line[u]) {
      sys->maintenance[u] = ctx->maintenance[u];
    }
  }
  return 1;
}

/* The two forms' own keys of [mission] (mission.h): a text gives one
 * form's. The vessel's keys belong to the speeds. */
#define FORM_KEYS 4
static const char *const form_keys[2][FORM_KEYS] = {
    {"speeds_mps", "speeds_sd_mps", "speed_sd_fraction", "sea_state_speed_factors"},
    {"demands", "demands_sd", "demand_sd_fraction", "sea_state_demand_factors"},
};

/* The line of the fixed key section/name in this text, 0 when not given. */
static int fixed_line(const parse_ctx_t *ctx, const char *section, const char *name) {
  const size_t i = key_index(&ctx->table, section, name);
  return ctx->given_len[SCOPE_FIXED][i] ? ctx->given_line[SCOPE_FIXED][i] : 0;
}

/* A key of the fixed sections that only one form has: its form, else -1. */
static int key_form(const key_def_t *k) {
  if (strcmp(k->info.section, "vessel") == 0) {
    return RC_MISSION_SPEEDS;
  }
  for (int f = 0; f < 2 && strcmp(k->info.section, "mission") == 0; f++) {
    for (size_t i = 0; i < FORM_KEYS; i++) {
      if (strcmp(form_keys[f][i], k->info.key) == 0) {
        return f;
      }
    }
  }
  return -1;
}

/* After pass 3: the mission's form is the one whose list the text gives
 * (demands or speeds_mps), else the base's; the other form's keys, and the
 * vessel's in a demand mission, are refused. A mission that changes form
 * starts with no uncertainty but what the text gives. */
static int settle_form(parse_ctx_t *ctx) {
  rc_scenario_t *s = &ctx->work;
  const int demands = fixed_line(ctx, "mission", "demands") != 0;
  const int speeds = fixed_line(ctx, "mission", "speeds_mps") != 0;
  const rc_mission_form_t form = demands   ? RC_MISSION_DEMANDS
                                 : speeds ? RC_MISSION_SPEEDS
                                          : ctx->base->mission_form;
  for (size_t i = 0; i < ctx->table.count; i++) {
    const key_def_t *k = &ctx->table.key[i];
    const int line = ctx->given_len[SCOPE_FIXED][i] ? ctx->given_line[SCOPE_FIXED][i] : 0;
    if (k->kind != NO_KIND || line == 0 || key_form(k) < 0 || key_form(k) == (int)form) {
      continue;
    }
    return fail_at(ctx, line, RC_E_INVALID_ARG, k->info.section, k->info.key,
                   form == RC_MISSION_DEMANDS
                       ? "a demand mission (demands) has no speeds and no vessel: use demands_sd, "
                         "demand_sd_fraction and sea_state_demand_factors"
                       : "this key belongs to a demand mission: give demands = ... (instead of "
                         "speeds_mps)");
  }
  if (form != ctx->base->mission_form) {
    if (!fixed_line(ctx, "mission", form_keys[form][1])) {
      s->speed_sd_steps = 1;
      memset(s->speed_sd_mps, 0, sizeof s->speed_sd_mps);
    }
    if (!fixed_line(ctx, "mission", form_keys[form][2])) {
      s->speed_sd_fraction = 0.0;
    }
    if (!fixed_line(ctx, "mission", form_keys[form][3])) {
      s->sea_factors = 0;
    }
    if (!fixed_line(ctx, "mission", "sea_state_weights")) {
      s->sea_states = 0;
    }
  }
  s->mission_form = form;
  return 1;
}

/* --- Whole-scenario checks --- */

/* Where a unit's key was given, for error reports: the unit section, else
 * the group section (line 0 when not given in this text). */
static int where_given(const parse_ctx_t *ctx, const rc_system_t *sys, size_t u,
                       const char *key, char *section, size_t size) {
  const size_t g = sys->unit[u].group;
  const size_t i = ctx ? key_index(&ctx->table, sys->group[g].kind->name, key) : 0;
  if (ctx && ctx->given_len[SCOPE_UNIT(u)][i]) {
    unit_section(sys, u, section, size);
    return ctx->given_line[SCOPE_UNIT(u)][i];
  }
  if (ctx && ctx->given_len[SCOPE_GROUP(g)][i]) {
    snprintf(section, size, "%s", sys->group[g].name);
    return ctx->given_line[SCOPE_GROUP(g)][i];
  }
  if (u == sys->group[g].first_unit) {
    snprintf(section, size, "%s", sys->group[g].name);
  } else {
    unit_section(sys, u, section, size);
  }
  return 0;
}

static rc_status_t check_system(const rc_system_t *sys, rc_scenario_error_t *err) {
  if (sys->groups == 0 || sys->groups > RC_MAX_GROUPS) {
    set_error(err, 0, "system", "groups", "a system needs 1 to %d groups", RC_MAX_GROUPS);
    return RC_E_INVALID_ARG;
  }
  size_t u = 0;
  for (size_t g = 0; g < sys->groups; g++) {
    const rc_group_t *grp = &sys->group[g];
    if (!valid_name(grp->name) || is_reserved(grp->name) || grp->kind == NULL ||
        grp->stage >= sys->stages ||
        grp->units == 0 || grp->units > RC_MAX_GROUP_UNITS || grp->first_unit != u) {
      set_error(err, 0, grp->name, "units", "invalid group (name, kind or 1 to %d units)",
                RC_MAX_GROUP_UNITS);
      return RC_E_INVALID_ARG;
    }
    for (size_t h = 0; h < g; h++) {
      if (strcmp(sys->group[h].name, grp->name) == 0) {
        set_error(err, 0, "system", "groups", "group \"%s\" is named twice", grp->name);
        return RC_E_INVALID_ARG;
      }
    }
    u += grp->units;
  }
  if (u != sys->units || u > RC_MAX_UNITS) {
    set_error(err, 0, "system", "groups", "the groups' units do not add up to the system's");
    return RC_E_INVALID_ARG;
  }
  for (u = 0; u < sys->units; u++) {
    const rc_unit_t *unit = &sys->unit[u];
    if (!valid_name(unit->name) || unit->group >= sys->groups ||
        rc_system_find_unit(sys, unit->name) != (int)u) {
      set_error(err, 0, unit->group < sys->groups ? sys->group[unit->group].name : "system",
                "units", "unit \"%s\": invalid or repeated name", unit->name);
      return RC_E_INVALID_ARG;
    }
  }
  if (sys->configurations == 0 || sys->configurations > RC_MAX_CONFIGURATIONS) {
    set_error(err, 0, "configurations", "", "no configuration (or more than %d)",
              RC_MAX_CONFIGURATIONS);
    return RC_E_INVALID_ARG;
  }
  for (size_t c = 0; c < sys->configurations; c++) {
    for (size_t g = 0; g < sys->groups; g++) {
      const unsigned mask = sys->configuration[c].subset[g];
      if (mask == 0 || mask >= (1u << sys->group[g].units)) {
        set_error(err, 0, "configurations", "", "configuration %zu is not a subset of units",
                  c);
        return RC_E_INVALID_ARG;
      }
    }
  }
  return RC_OK;
}

/* --- The models at the scenario's extremes --- */

static size_t key_length(const key_def_t *k, const void *base);

/* The vessel model gives a finite, non-negative power and demand on every
 * step. */
static int vessel_ok(const rc_scenario_t *s) {
  rc_mission_t mission;
  if (rc_scenario_mission(s, &mission) != RC_OK) {
    return 0;
  }
  for (size_t t = 0; t < mission.steps; t++) {
    for (size_t k = 0; k < s->system.stages; k++) {
      const double d = mission.demand[t].stage[k];
      if (!isfinite(d) || d < 0.0) {
        return 0;
      }
    }
  }
  return 1;
}

/* The most a unit of group g may carry: its stage's largest demand. */
static double max_load(const rc_scenario_t *s, size_t g) {
  rc_mission_t mission;
  double most = 0.0;
  if (rc_scenario_mission(s, &mission) == RC_OK) {
    for (size_t t = 0; t < mission.steps; t++) {
      const double d = mission.demand[t].stage[s->system.group[g].stage];
      most = d > most ? d : most;
    }
  }
  return most;
}

/* The unit's kind finds its model sound at the scenario's extremes. */
static int unit_ok(const rc_scenario_t *s, const rc_unit_t *unit, const char **why) {
  const rc_kind_t *kind = s->system.group[unit->group].kind;
  return kind->check(&unit->model, s->steps, max_load(s, unit->group), why);
}

/* The key of `kind` that breaks unit block b's check over `steps` steps at
 * `max_load`: the first whose default (the kind's) makes it pass; kind->keys
 * when none alone does. */
static size_t kind_culprit(const rc_kind_t *kind, const rc_kind_block_t *b, size_t steps,
                           double max_load) {
  rc_kind_block_t fresh;
  rc_kind_defaults(kind, &fresh);
  for (size_t j = 0; j < kind->keys; j++) {
    const rc_kind_key_t *k = &kind->key[j];
    rc_kind_block_t trial = *b;
    const size_t n = k->max_len > 1 ? read_size(&fresh, k->count_offset) : 1;
    memcpy(trial.bytes + k->offset, fresh.bytes + k->offset, n * sizeof(double));
    if (k->max_len > 1) {
      write_size(&trial, k->count_offset, n);
    }
    const char *why = NULL;
    if (kind->check(&trial, steps, max_load, &why)) {
      return j;
    }
  }
  return kind->keys;
}

/* The key that breaks a model: the first whose default makes the check
 * pass. For the vessel (unit == SIZE_MAX) the fixed sections' keys (the
 * reference scenario's values), for a unit its kind's keys (the kind's
 * defaults). t->count when none alone does. */
static size_t culprit_key(const key_table_t *t, const rc_scenario_t *s, size_t unit) {
  const rc_system_t *sys = &s->system;
  if (unit != SIZE_MAX) {
    const rc_unit_t *u = &sys->unit[unit];
    const rc_kind_t *kind = sys->group[u->group].kind;
    const size_t j = kind_culprit(kind, &u->model, s->steps, max_load(s, u->group));
    return j == kind->keys ? t->count : key_index(t, kind->name, kind->key[j].name);
  }
  rc_scenario_t *trial = malloc(sizeof *trial);
  rc_scenario_t *ref = malloc(sizeof *ref);
  size_t found = t->count;
  if (trial == NULL || ref == NULL) {
    free(trial);
    free(ref);
    return found;
  }
  rc_scenario_default(ref);
  for (size_t i = 0; i < t->count && found == t->count; i++) {
    const key_def_t *k = &t->key[i];
    if (k->type != KEY_NUMBER || k->kind != NO_KIND) {
      continue;
    }
    *trial = *s;
    const size_t n = key_length(k, ref);
    memcpy((char *)trial + k->offset, (const char *)ref + k->offset, n * sizeof(double));
    if (k->count_offset != NO_COUNT) {
      write_size(trial, k->count_offset, n);
    }
    found = vessel_ok(trial) ? i : found;
  }
  free(trial);
  free(ref);
  return found;
}

/* The vessel and every unit's model (its kind's check) at the scenario's
 * extremes; on failure the key named is the one whose reference value
 * would make the model work. */
static rc_status_t check_models(const key_table_t *t, const rc_scenario_t *s,
                                rc_scenario_error_t *err, const parse_ctx_t *ctx) {
  const rc_system_t *sys = &s->system;
  if (!vessel_ok(s)) {
    const size_t i = culprit_key(t, s, SIZE_MAX);
    if (i == t->count) {
      set_error(err, 0, "vessel", "",
                "the vessel model gives no finite, non-negative power for the mission's "
                "speeds");
    } else {
      set_error(err, ctx ? ctx->given_line[SCOPE_FIXED][i] : 0, t->key[i].info.section,
                t->key[i].info.key,
                "the vessel model gives no finite, non-negative power for the mission's "
                "speeds with this value (the reference value works)");
    }
    return RC_E_INVALID_ARG;
  }
  for (size_t u = 0; u < sys->units; u++) {
    const rc_unit_t *unit = &sys->unit[u];
    const char *what = "the model fails";
    if (unit_ok(s, unit, &what)) {
      continue;
    }
    const size_t i = culprit_key(t, s, u);
    char section[48];
    if (i == t->count) {
      unit_section(sys, u, section, sizeof section);
      set_error(err, 0, section, "", "unit %s: %s", unit->name, what);
    } else {
      const int line = where_given(ctx, sys, u, t->key[i].info.key, section, sizeof section);
      set_error(err, line, section, t->key[i].info.key,
                "unit %s: %s with this value (the reference value works)", unit->name,
                what);
    }
    return RC_E_INVALID_ARG;
  }
  return RC_OK;
}

/* Keys set for a whole group hold one value for all its units. */
static rc_status_t check_group_wide(const key_table_t *t, const rc_system_t *sys, size_t u,
                                    rc_scenario_error_t *err) {
  const rc_group_t *grp = &sys->group[sys->unit[u].group];
  const int index = kind_index(t, grp->kind);
  const rc_unit_t *first = &sys->unit[grp->first_unit];
  for (size_t i = 0; i < t->count; i++) {
    const key_def_t *k = &t->key[i];
    if (k->kind != index || k->type != KEY_NUMBER || !k->group_only) {
      continue;
    }
    const size_t n = key_length(k, first);
    if (n != key_length(k, &sys->unit[u]) ||
        memcmp((const char *)first + k->offset, (const char *)&sys->unit[u] + k->offset,
               n * sizeof(double)) != 0) {
      set_error(err, 0, grp->name, k->info.key,
                "must be the same for every unit of the group (unit %s differs)",
                sys->unit[u].name);
      return RC_E_INVALID_ARG;
    }
  }
  return RC_OK;
}

/* The kind's checks across keys (an ordered table). */
static rc_status_t check_unit_keys(const parse_ctx_t *ctx, const rc_system_t *sys, size_t u,
                                   rc_scenario_error_t *err) {
  const rc_kind_t *kind = rc_system_unit_kind(sys, u);
  const char *why = NULL;
  const char *key = kind->check_keys ? kind->check_keys(&sys->unit[u].model, &why) : NULL;
  if (key == NULL) {
    return RC_OK;
  }
  char section[48];
  const int line = where_given(ctx, sys, u, key, section, sizeof section);
  set_error(err, line, section, key, "%s", why ? why : "inconsistent values");
  return RC_E_INVALID_ARG;
}

/* Uncertain demand: one standard deviation, or one per step, and not both
 * ways of giving it; one speed factor per sea-state weight. */
static rc_status_t check_speed_sd(const rc_scenario_t *s, rc_scenario_error_t *err) {
  const char *const *keys = form_keys[s->mission_form == RC_MISSION_DEMANDS];
  if (s->speed_sd_steps != 1 && s->speed_sd_steps != s->steps) {
    set_error(err, 0, "mission", keys[1],
              "%zu values for %zu steps: give one for every step, or one per step",
              s->speed_sd_steps, s->steps);
    return RC_E_INVALID_ARG;
  }
  for (size_t t = 0; s->speed_sd_fraction > 0.0 && t < s->speed_sd_steps; t++) {
    if (s->speed_sd_mps[t] > 0.0) {
      set_error(err, 0, "mission", keys[2], "set either %s or %s, not both", keys[2], keys[1]);
      return RC_E_INVALID_ARG;
    }
  }
  if (s->sea_states != s->sea_factors) {
    set_error(err, 0, "mission", keys[3],
              "%zu factors for %zu sea_state_weights: give one factor per weight",
              s->sea_factors, s->sea_states);
    return RC_E_INVALID_ARG;
  }
  return RC_OK;
}

static rc_status_t check_scenario(const key_table_t *t, const rc_scenario_t *s,
                                  rc_scenario_error_t *err, const parse_ctx_t *ctx) {
  const rc_system_t *sys = &s->system;
  if (s->steps == 0 || s->steps > RC_MAX_STEPS || (unsigned)s->mission_form > 1) {
    set_error(err, 0, "mission", form_keys[s->mission_form == RC_MISSION_DEMANDS][0],
              "a mission has 1 to %d steps", RC_MAX_STEPS);
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = check_speed_sd(s, err);
  st = st ? st : check_system(sys, err);
  if (st != RC_OK) {
    return st;
  }
  for (size_t u = 0; u < sys->units; u++) {
    st = check_unit_keys(ctx, sys, u, err);
    st = st ? st : check_group_wide(t, sys, u, err);
    if (st != RC_OK) {
      return st;
    }
  }
  for (size_t u = 0; u < sys->units; u++) {
    const uint64_t past = s->steps >= 64 ? 0 : ~(uint64_t)0 << s->steps;
    if (sys->maintenance[u] & past) {
      size_t t = s->steps;
      while (!((sys->maintenance[u] >> t) & 1u)) {
        t++;
      }
      set_error(err, ctx ? ctx->maintenance_line[u] : 0, "maintenance", sys->unit[u].name,
                "step %zu is past the mission's last step %zu", t + 1, s->steps);
      return RC_E_INVALID_ARG;
    }
  }
  for (size_t t = 0; t < s->steps; t++) {
    size_t allowed = 0;
    for (size_t c = 0; c < sys->configurations; c++) {
      allowed += (size_t)rc_system_allowed(sys, c, t);
    }
    if (allowed > 0) {
      continue;
    }
    /* Name the last unit in maintenance then (the one that closed the step). */
    size_t culprit = sys->units;
    for (size_t u = 0; u < sys->units; u++) {
      if ((sys->maintenance[u] >> t) & 1u) {
        if (culprit == sys->units || (ctx && ctx->maintenance_line[u] >=
                                                 ctx->maintenance_line[culprit])) {
          culprit = u;
        }
      }
    }
    if (culprit < sys->units) {
      set_error(err, ctx ? ctx->maintenance_line[culprit] : 0, "maintenance",
                sys->unit[culprit].name,
                "no allowed configuration is left on step %zu: every one runs a unit in "
                "maintenance",
                t + 1);
    } else {
      set_error(err, 0, "configurations", "", "no allowed configuration on step %zu", t + 1);
    }
    return RC_E_INVALID_ARG;
  }
  rc_mission_t mission;
  if (rc_scenario_mission(s, &mission) != RC_OK) {
    if (s->mission_form == RC_MISSION_DEMANDS) {
      set_error(err, 0, "mission", "demands", "a demand outside 0 to %g", RC_MAX_DEMAND);
    } else {
      set_error(err, 0, "vessel", "", "the vessel model has no positive propeller speed for "
                                      "the mission's speeds");
    }
    return RC_E_INVALID_ARG;
  }
  return check_models(t, s, err, ctx);
}

/* A system whose every group names a kind (a key table can be built). */
static int kinds_set(const rc_system_t *sys) {
  for (size_t g = 0; g < sys->groups && g < RC_MAX_GROUPS; g++) {
    if (sys->group[g].kind == NULL) {
      return 0;
    }
  }
  return 1;
}

rc_status_t rc_scenario_validate(const rc_scenario_t *s, rc_scenario_error_t *err) {
  if (s == NULL) {
    return RC_E_INVALID_ARG;
  }
  key_table_t *t = malloc(sizeof *t);
  if (t == NULL) {
    set_error(err, 0, "", "", "out of memory");
    return RC_E_NO_MEMORY;
  }
  /* A malformed system (a group without a kind) is found by the checks. */
  const int sound = s->system.groups <= RC_MAX_GROUPS && kinds_set(&s->system);
  build_keys(t, NULL, sound ? &s->system : NULL);
  rc_status_t st = check_scenario(t, s, err, NULL);
  free(t);
  return st;
}

rc_status_t rc_scenario_parse(rc_scenario_t *scenario, const char *text,
                              rc_scenario_error_t *err) {
  return rc_scenario_parse_kinds(scenario, text, NULL, err);
}

rc_status_t rc_scenario_parse_kinds(rc_scenario_t *scenario, const char *text,
                                    const rc_kinds_t *kinds, rc_scenario_error_t *err) {
  if (scenario == NULL || text == NULL || !kinds_set(&scenario->system)) {
    return RC_E_INVALID_ARG;
  }
  if (err) {
    memset(err, 0, sizeof *err);
  }
  if (!check_line_lengths(text, err)) {
    return RC_E_PARSE;
  }
  parse_ctx_t *ctx = calloc(1, sizeof *ctx);
  if (ctx == NULL) {
    set_error(err, 0, "", "", "out of memory");
    return RC_E_NO_MEMORY;
  }
  ctx->base = scenario;
  ctx->work = *scenario;
  rc_kinds_t builtin;
  rc_kinds_builtin(&builtin);
  ctx->kinds = kinds != NULL ? kinds : &builtin;
  build_keys(&ctx->table, ctx->kinds, &scenario->system);
  ctx->status = RC_E_PARSE;
  rc_status_t st = RC_OK;
  if (!run_pass(ctx, text, PASS_SYSTEM) || !build_chain(ctx) ||
      !run_pass(ctx, text, PASS_GROUPS) || !build_structure(ctx) ||
      !run_pass(ctx, text, PASS_VALUES) || !compose(ctx) || !settle_form(ctx)) {
    st = ctx->status;
    if (err) {
      *err = ctx->error;
    }
  } else {
    st = check_scenario(&ctx->table, &ctx->work, err, ctx);
    if (st == RC_OK) {
      *scenario = ctx->work;
    }
  }
  free(ctx);
  return st;
}

rc_status_t rc_scenario_mission(const rc_scenario_t *s, rc_mission_t *mission) {
  if (s == NULL || mission == NULL) {
    return RC_E_INVALID_ARG;
  }
  rc_mission_t built;
  rc_status_t st =
      s->mission_form == RC_MISSION_DEMANDS
          ? rc_mission_build_demands(&built, &s->system, s->speed_mps, s->steps)
          : rc_mission_build(&built, &s->vessel, &s->system, s->speed_mps, s->steps);
  double sd[RC_MAX_STEPS];
  if (st == RC_OK) {
    rc_scenario_speed_sd(s, s->speed_mps, s->steps, sd);
    st = rc_mission_set_speed_sd(&built, sd, s->steps);
  }
  if (st == RC_OK) {
    st = rc_mission_set_sea_states(&built, s->sea_state_weight, s->sea_state_speed_factor,
                                   s->sea_states);
  }
  if (st == RC_OK) {
    *mission = built;
  }
  return st;
}

void rc_scenario_speed_sd(const rc_scenario_t *s, const double *speeds, size_t steps,
                          double *sd_mps) {
  assert(s != NULL && speeds != NULL && sd_mps != NULL && steps <= RC_MAX_STEPS);
  for (size_t t = 0; t < steps; t++) {
    const double listed =
        s->speed_sd_steps == 1 ? s->speed_sd_mps[0]
                               : (t < s->speed_sd_steps ? s->speed_sd_mps[t] : 0.0);
    sd_mps[t] = s->speed_sd_fraction > 0.0 ? s->speed_sd_fraction * speeds[t] : listed;
  }
}

/* --- Dump --- */

/* Bounded appends that keep counting past the end, like snprintf; `col`
 * is the length of the current line. */
typedef struct {
  char *buf;
  size_t size;
  size_t len;
  size_t col;
} writer_t;

static void put(writer_t *w, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  char *at = w->len < w->size ? w->buf + w->len : NULL;
  size_t room = w->len < w->size ? w->size - w->len : 0;
  char text[512];
  int n = vsnprintf(text, sizeof text, fmt, ap);
  va_end(ap);
  if (n <= 0) {
    return;
  }
  assert((size_t)n < sizeof text);
  if (room > 0) {
    snprintf(at, room, "%s", text);
  }
  w->len += (size_t)n;
  const char *nl = strrchr(text, '\n');
  w->col = nl ? strlen(nl + 1) : w->col + (size_t)n;
}

/* An integer below 10^7 in full, else the shortest %g text that reads back
 * to exactly x (at most "%.17g"). */
static void put_number(writer_t *w, double x) {
  char text[40];
  if (x == floor(x) && fabs(x) < 1e7) {
    put(w, "%.0f", x);
    return;
  }
  for (int precision = 1; precision <= 17; precision++) {
    snprintf(text, sizeof text, "%.*g", precision, x);
    if (strtod(text, NULL) == x) {
      break;
    }
  }
  put(w, "%s", text);
}

/* A key's n numbers at base + k->offset. */
static void put_numbers(writer_t *w, const key_def_t *k, const void *base, size_t n) {
  for (size_t j = 0; j < n; j++) {
    put_number(w, read_double(base, k->offset + j * sizeof(double)));
    /* Eight values per line keeps every line within inih's limit. */
    put(w, "%s", j + 1 == n ? "" : ((j + 1) % 8 == 0 ? ",\n    " : ", "));
  }
  put(w, "\n");
}

static size_t key_length(const key_def_t *k, const void *base) {
  return k->count_offset == NO_COUNT ? 1 : read_size(base, k->count_offset);
}

static int same_values(const key_def_t *k, const rc_unit_t *a, const rc_unit_t *b) {
  const size_t n = key_length(k, a);
  return n == key_length(k, b) && memcmp((const char *)a + k->offset,
                                         (const char *)b + k->offset, n * sizeof(double)) == 0;
}

/* Line width of the wrapped lists (configurations); well within inih's. */
#define DUMP_WIDTH 96

static void put_configuration_list(writer_t *w, const rc_system_t *sys) {
  char name[RC_CONFIGURATION_NAME_MAX];
  for (size_t c = 0; c < sys->configurations; c++) {
    rc_system_configuration_name(sys, c, name, sizeof name);
    const size_t len = strlen(name);
    if (c > 0) {
      put(w, ",%s", w->col + 2 + len > DUMP_WIDTH ? "\n    " : " ");
    }
    if (w->col + len <= DUMP_WIDTH) {
      put(w, "%s", name);
      continue;
    }
    /* A name longer than a line: break it after a '+' or '/'. */
    for (const char *p = name; *p;) {
      const size_t unit = strcspn(p, "+/");
      const size_t seg = unit + (p[unit] ? 1 : 0);
      if (p != name && w->col + seg > DUMP_WIDTH) {
        put(w, "\n    ");
      }
      put(w, "%.*s", (int)seg, p);
      p += seg;
    }
  }
  put(w, "\n");
}

/* Steps as 1-based N or N-M. */
static void put_steps(writer_t *w, uint64_t bits) {
  int first = 1;
  for (size_t t = 0; t < RC_MAX_STEPS; t++) {
    if (!((bits >> t) & 1u)) {
      continue;
    }
    size_t end = t;
    while (end + 1 < RC_MAX_STEPS && ((bits >> (end + 1)) & 1u)) {
      end++;
    }
    put(w, "%s", first ? "" : ", ");
    if (end > t) {
      put(w, "%zu-%zu", t + 1, end + 1);
    } else {
      put(w, "%zu", t + 1);
    }
    first = 0;
    t = end;
  }
  put(w, "\n");
}

static size_t full_configurations(const rc_system_t *sys) {
  size_t total = 1;
  for (size_t g = 0; g < sys->groups; g++) {
    total *= ((size_t)1 << sys->group[g].units) - 1;
  }
  return total;
}

/* [chain]: every stage's name, unit, efficiency and load. */
static void put_chain(writer_t *w, const key_table_t *t, const rc_system_t *sys) {
  put(w, "\n[chain]\n");
  for (size_t key = 0; key < CHAIN_KEYS; key++) {
    put(w, "; %s\n%s = ", t->key[key_index(t, "chain", chain_keys[key])].info.meaning,
        chain_keys[key]);
    for (size_t k = 0; k < sys->stages; k++) {
      put(w, "%s", k ? ", " : "");
      if (key == CHAIN_STAGES || key == CHAIN_UNITS) {
        put(w, "%s", key == CHAIN_STAGES ? sys->stage[k].name : sys->stage[k].unit);
      } else {
        put_number(w, key == CHAIN_EFFICIENCIES ? sys->stage[k].efficiency : sys->stage[k].load);
      }
    }
    put(w, "\n");
  }
}

/* A group section: its structure and every number of its first unit. */
static void put_group(writer_t *w, const key_table_t *t, const rc_system_t *sys, size_t g) {
  const rc_group_t *grp = &sys->group[g];
  const rc_unit_t *first = &sys->unit[grp->first_unit];
  const int index = kind_index(t, grp->kind);
  put(w, "\n[%s]\n", grp->name);
  for (size_t i = 0; i < t->count; i++) {
    const key_def_t *k = &t->key[i];
    if (k->kind != index) {
      continue;
    }
    put(w, "; %s [%s]\n%s = ", k->info.meaning, k->info.unit, k->info.key);
    if (k->type == KEY_KIND) {
      put(w, "%s\n", grp->kind->name);
    } else if (k->type == KEY_DELIVERS) {
      put(w, "%s\n", sys->stage[grp->stage].name);
    } else if (k->type == KEY_UNITS) {
      for (size_t u = 0; u < grp->units; u++) {
        put(w, "%s%s", u ? ", " : "", sys->unit[grp->first_unit + u].name);
      }
      put(w, "\n");
    } else {
      put_numbers(w, k, first, key_length(k, first));
    }
  }
}

/* A unit section with the values where the unit differs from the group's
 * first (lists that share a length go together). */
static void put_unit(writer_t *w, const key_table_t *t, const rc_system_t *sys, size_t u) {
  const rc_group_t *grp = &sys->group[sys->unit[u].group];
  const rc_unit_t *unit = &sys->unit[u], *first = &sys->unit[grp->first_unit];
  const int index = kind_index(t, grp->kind);
  int header = 0;
  for (size_t i = 0; i < t->count; i++) {
    const key_def_t *k = &t->key[i];
    if (k->kind != index || k->type != KEY_NUMBER || k->group_only) {
      continue;
    }
    int differs = !same_values(k, unit, first);
    for (size_t j = 0; k->count_offset != NO_COUNT && j < t->count; j++) {
      if (t->key[j].kind == index && t->key[j].count_offset == k->count_offset) {
        differs |= !same_values(&t->key[j], unit, first);
      }
    }
    if (!differs) {
      continue;
    }
    if (!header) {
      put(w, "\n[%s.%s]\n", grp->name, unit->name);
      header = 1;
    }
    put(w, "%s = ", k->info.key);
    put_numbers(w, k, unit, key_length(k, unit));
  }
}

size_t rc_scenario_dump(const rc_scenario_t *s, char *buf, size_t size) {
  assert(s != NULL);
  const rc_system_t *sys = &s->system;
  writer_t w = {.buf = buf, .size = size, .len = 0, .col = 0};
  if (buf && size) {
    buf[0] = '\0';
  }
  key_table_t *t = malloc(sizeof *t);
  if (t == NULL || !kinds_set(sys)) {
    free(t);
    return 0;
  }
  build_keys(t, NULL, sys);
  put(&w, "# reconf scenario: every key with its effective value (docs/scenario.md,\n"
          "# docs/system.md)\n");
  const char *section = "";
  for (size_t i = 0; i < t->count; i++) {
    const key_def_t *k = &t->key[i];
    if (k->kind != NO_KIND || k->type != KEY_NUMBER || strcmp(k->info.section, "system") == 0) {
      continue; /* [system]'s number goes with its groups, below */
    }
    if ((key_form(k) >= 0 && key_form(k) != (int)s->mission_form) ||
        (strcmp(k->info.section, "electrical") == 0 && !reference_chain(sys))) {
      continue; /* the other form's keys; a chain of its own goes in [chain], below */
    }
    if (key_length(k, s) == 0) {
      continue; /* an empty list (no sea states) is the default, and no value parses */
    }
    if (strcmp(section, k->info.section) != 0) {
      section = k->info.section;
      put(&w, "\n[%s]\n", section);
    }
    put(&w, "; %s [%s]\n%s = ", k->info.meaning, k->info.unit, k->info.key);
    put_numbers(&w, k, s, key_length(k, s));
  }
  if (!reference_chain(sys)) {
    put_chain(&w, t, sys);
  }
  put(&w, "\n[system]\n; %s\ngroups = ", t->key[key_index(t, "system", "groups")].info.meaning);
  for (size_t g = 0; g < sys->groups; g++) {
    put(&w, "%s%s", g ? ", " : "", sys->group[g].name);
  }
  const key_def_t *switches = &t->key[key_index(t, "system", "max_switches")];
  put(&w, "\n; %s [%s]\n%s = ", switches->info.meaning, switches->info.unit,
      switches->info.key);
  put_numbers(&w, switches, s, 1);
  for (size_t g = 0; g < sys->groups; g++) {
    put_group(&w, t, sys, g);
    for (size_t u = sys->group[g].first_unit + 1;
         u < sys->group[g].first_unit + sys->group[g].units; u++) {
      put_unit(&w, t, sys, u);
    }
  }
  if (sys->configurations != full_configurations(sys)) {
    put(&w, "\n[configurations]\n; %s\nallowed = ",
        t->key[key_index(t, "configurations", "allowed")].info.meaning);
    put_configuration_list(&w, sys);
  }
  int header = 0;
  for (size_t u = 0; u < sys->units; u++) {
    if (sys->maintenance[u] == 0) {
      continue;
    }
    if (!header) {
      put(&w, "\n[maintenance]\n; %s\n",
          t->key[key_index(t, "maintenance", "<unit>")].info.meaning);
      header = 1;
    }
    put(&w, "%s = ", sys->unit[u].name);
    put_steps(&w, sys->maintenance[u]);
  }
  free(t);
  return w.len;
}

/* --- One unit of a kind, key by key (reconf-kind) --- */

/* The error for key `key` of `kind`: no line, the kind's name as section. */
static rc_status_t kind_key_error(rc_scenario_error_t *err, rc_status_t st, const rc_kind_t *kind,
                                  const char *key, const char *fmt, ...) {
  if (err != NULL) {
    err->line = 0;
    snprintf(err->section, sizeof err->section, "%s", kind->name);
    snprintf(err->key, sizeof err->key, "%s", key);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
  }
  return st;
}

/* Another list of the kind that shares k's length, or NULL. */
static const rc_kind_key_t *length_partner(const rc_kind_t *kind, const rc_kind_key_t *k) {
  for (size_t j = 0; k->max_len > 1 && j < kind->keys; j++) {
    const rc_kind_key_t *o = &kind->key[j];
    if (o != k && o->max_len > 1 && o->count_offset == k->count_offset) {
      return o;
    }
  }
  return NULL;
}

rc_status_t rc_scenario_set_kind_key(const rc_kind_t *kind, rc_kind_block_t *block,
                                     const char *key, const char *value,
                                     rc_scenario_error_t *err) {
  assert(kind != NULL && block != NULL && key != NULL && value != NULL);
  const rc_kind_key_t *k = rc_kind_find_key(kind, key);
  if (k == NULL) {
    return kind_key_error(err, RC_E_UNKNOWN_KEY, kind, key, "unknown key for a unit of kind %s",
                          kind->name);
  }
  char buf[PENDING_MAX];
  if (strlen(value) >= sizeof buf) {
    return kind_key_error(err, RC_E_PARSE, kind, key, "value too long");
  }
  snprintf(buf, sizeof buf, "%s", value);
  rc_kind_block_t work = *block;
  size_t n = 0;
  for (char *p = buf, *comma = buf; comma != NULL; p = comma + 1) {
    comma = strchr(p, ',');
    if (comma != NULL) {
      *comma = '\0';
    }
    trim(p);
    const char *why = NULL;
    double x = 0.0;
    char problem[160];
    if (n >= k->max_len) {
      return kind_key_error(err, RC_E_INVALID_ARG, kind, key, "more than %zu value%s",
                            k->max_len, k->max_len == 1 ? "" : "s");
    }
    if (!parse_number(p, &x, &why)) {
      return kind_key_error(err, RC_E_PARSE, kind, key, "%s in \"%s\"", why, value);
    }
    if (value_problem(k->range, 1, k->lo, k->hi, k->unit, x, problem, sizeof problem)) {
      return kind_key_error(err, RC_E_INVALID_ARG, kind, key, "%s", problem);
    }
    rc_kind_set_value(&work, k->offset + n++ * sizeof(double), x);
  }
  if (k->max_len > 1) {
    const rc_kind_key_t *partner = length_partner(kind, k);
    const size_t had = read_size(&work, k->count_offset);
    if (partner != NULL && n != had) {
      return kind_key_error(err, RC_E_INVALID_ARG, kind, key,
                            "%zu values, but %s has %zu; the two lists must have the same length",
                            n, partner->name, had);
    }
    for (size_t i = n; i < k->max_len; i++) {
      rc_kind_set_value(&work, k->offset + i * sizeof(double), 0.0); /* no stale rows */
    }
    write_size(&work, k->count_offset, n);
  }
  *block = work;
  return RC_OK;
}

rc_status_t rc_scenario_check_kind_unit(const rc_kind_t *kind, const rc_kind_block_t *block,
                                        size_t steps, double max_load,
                                        rc_scenario_error_t *err) {
  assert(kind != NULL && block != NULL);
  const char *why = NULL;
  const char *key = kind->check_keys ? kind->check_keys(block, &why) : NULL;
  if (key != NULL) {
    return kind_key_error(err, RC_E_INVALID_ARG, kind, key, "%s",
                          why ? why : "inconsistent values");
  }
  why = "the model fails";
  if (kind->check(block, steps, max_load, &why)) {
    return RC_OK;
  }
  const size_t j = kind_culprit(kind, block, steps, max_load);
  if (j == kind->keys) {
    return kind_key_error(err, RC_E_INVALID_ARG, kind, "", "%s", why);
  }
  return kind_key_error(err, RC_E_INVALID_ARG, kind, kind->key[j].name,
                        "%s with this value (the kind's default works)", why);
}

/* --- A kind's key table, for the docs --- */

/* A key's range as the docs say it (the parser's words, without "must be"). */
static const char *range_doc(range_t range) {
  const char *text = range_text(range);
  return strncmp(text, "must be ", 8) == 0 ? text + 8 : text;
}

size_t rc_scenario_kind_keys_markdown(const rc_kind_t *kind, char *buf, size_t size) {
  writer_t w = {.buf = buf, .size = size, .len = 0, .col = 0};
  if (buf && size) {
    buf[0] = '\0';
  }
  if (kind == NULL) {
    return 0;
  }
  rc_unit_t fresh;
  rc_system_unit_defaults(&fresh, kind, "U");
  key_table_t *t = malloc(sizeof *t);
  if (t == NULL) {
    return 0;
  }
  t->count = t->kinds = 0;
  add_kind(t, kind);
  put(&w, "| Key | Unit | Default | Range | Limits | Meaning |\n"
          "| --- | --- | --- | --- | --- | --- |\n");
  for (size_t i = 0; i < t->count; i++) {
    const key_def_t *k = &t->key[i];
    put(&w, "| `%s` | %s | `", k->info.key, k->info.unit);
    if (k->type == KEY_KIND) {
      put(&w, "%s` | a kind's name | - |", kind->name);
    } else if (k->type == KEY_UNITS) {
      put(&w, "-` | 1 to %d names | - |", RC_MAX_GROUP_UNITS);
    } else if (k->type == KEY_DELIVERS) {
      put(&w, "%s` | a stage of the chain | - |", kind->delivers);
    } else {
      const size_t n = key_length(k, &fresh);
      for (size_t j = 0; j < n; j++) {
        put(&w, "%s", j ? ", " : "");
        put_number(&w, read_double(&fresh, k->offset + j * sizeof(double)));
      }
      put(&w, "` | %s%s |", range_doc(k->range), k->max_len > 1 ? "; a list" : "");
      if (k->bounded) {
        put(&w, " ");
        if (k->lo > 0.0) {
          put_number(&w, k->lo);
        } else {
          put(&w, "0");
        }
        put(&w, " to ");
        put_number(&w, k->hi);
        put(&w, " |");
      } else {
        put(&w, " - |");
      }
    }
    put(&w, " %s%s |\n", k->info.meaning, k->group_only ? " (group only)" : "");
  }
  free(t);
  return w.len;
}
