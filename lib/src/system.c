/* The system description (system.h):
 * 1. groups and units are filled in by the caller (the scenario parser, or
 *    rc_system_reference for the reference vessel);
 * 2. rc_system_layout numbers the units' state and parameter dimensions and
 *    enumerates every combination of one non-empty subset per group;
 * 3. rc_system_restrict drops configurations the description excludes, and
 *    maintenance bits exclude more, step by step (rc_system_allowed). */
#include "reconf/system.h"

#include "reconf/kinds_builtin.h"

#include <assert.h>
#include <ctype.h>
#include <stdio.h>
#include <string.h>

int rc_system_find_stage(const rc_system_t *sys, const char *name) {
  for (size_t k = 0; sys != NULL && name != NULL && k < sys->stages; k++) {
    if (strcmp(sys->stage[k].name, name) == 0) {
      return (int)k;
    }
  }
  return -1;
}

void rc_system_reference_chain(rc_system_t *sys) {
  assert(sys != NULL);
  memset(sys->stage, 0, sizeof sys->stage);
  sys->stages = 2;
  sys->stage[0] = (rc_stage_t){"shaft", "kW", 1.0, 0.0};
  sys->stage[1] = (rc_stage_t){"electrical", "kW", 0.85, 6.0}; /* eta and the hotel load */
}

static void set_group(rc_system_t *sys, size_t g, const char *name, const rc_kind_t *kind,
                      size_t stage, size_t units) {
  snprintf(sys->group[g].name, sizeof sys->group[g].name, "%s", name);
  sys->group[g].kind = kind;
  sys->group[g].stage = stage;
  sys->group[g].units = units;
}

void rc_system_unit_defaults(rc_unit_t *unit, const rc_kind_t *kind, const char *name) {
  assert(unit != NULL && kind != NULL && name != NULL);
  memset(unit, 0, sizeof *unit);
  snprintf(unit->name, sizeof unit->name, "%s", name);
  rc_kind_defaults(kind, &unit->model);
}

const rc_kind_t *rc_system_unit_kind(const rc_system_t *sys, size_t unit) {
  assert(sys != NULL && unit < sys->units);
  return sys->group[sys->unit[unit].group].kind;
}

double rc_system_initial_state(const rc_system_t *sys, size_t unit, size_t d) {
  const rc_kind_t *kind = rc_system_unit_kind(sys, unit);
  assert(d < kind->states);
  return rc_kind_value(&sys->unit[unit].model, kind->state[d].initial_offset);
}

rc_normal_prior_t rc_system_prior(const rc_system_t *sys, size_t unit, size_t d) {
  const rc_kind_t *kind = rc_system_unit_kind(sys, unit);
  assert(d < kind->params);
  const rc_kind_block_t *b = &sys->unit[unit].model;
  return (rc_normal_prior_t){rc_kind_value(b, kind->param[d].mean_offset),
                             rc_kind_value(b, kind->param[d].sd_offset)};
}

void rc_system_reference(rc_system_t *sys) {
  assert(sys != NULL);
  memset(sys, 0, sizeof *sys);
  sys->groups = 2;
  set_group(sys, 0, "engine", &rc_kind_boost_leak, 1, 2); /* electrical */
  set_group(sys, 1, "motor", &rc_kind_eccentricity, 0, 2);  /* shaft */
  rc_system_unit_defaults(&sys->unit[0], &rc_kind_boost_leak, "E1");
  rc_system_unit_defaults(&sys->unit[1], &rc_kind_boost_leak, "E2");
  rc_system_unit_defaults(&sys->unit[2], &rc_kind_eccentricity, "M1"); /* e = 2e-3 (Eq. 19) */
  rc_system_unit_defaults(&sys->unit[3], &rc_kind_eccentricity, "M2");
  rc_kind_set_value(&sys->unit[3].model, offsetof(rc_eccentricity_t, eccentricity), 1e-5);
  rc_system_reference_chain(sys);
  const char *why = NULL;
  rc_status_t st = rc_system_layout(sys, &why);
  assert(st == RC_OK);
  (void)st;
}

/* 1 to RC_MAX_STAGES named stages, each efficiency in (0, 1] (stage 0's
 * exactly 1: nothing converts into the mission), each load finite >= 0. */
static rc_status_t check_chain(const rc_system_t *sys, const char **why) {
  if (sys->stages == 0 || sys->stages > RC_MAX_STAGES) {
    *why = "a chain needs 1 to 4 stages";
    return RC_E_INVALID_ARG;
  }
  for (size_t k = 0; k < sys->stages; k++) {
    const rc_stage_t *st = &sys->stage[k];
    if (st->name[0] == '\0' || st->unit[0] == '\0') {
      *why = "a stage without a name or a unit";
      return RC_E_INVALID_ARG;
    }
    if (!(st->efficiency > 0.0 && st->efficiency <= 1.0) || (k == 0 && st->efficiency != 1.0)) {
      *why = "a stage's efficiency must be in (0, 1] (the mission's stage: 1)";
      return RC_E_INVALID_ARG;
    }
    if (!(st->load >= 0.0 && st->load <= 1e12)) {
      *why = "a stage's load must be finite and >= 0";
      return RC_E_INVALID_ARG;
    }
  }
  return RC_OK;
}

/* Unit indices and dimensions from the groups' unit counts. */
static rc_status_t number_units(rc_system_t *sys, const char **why) {
  size_t unit = 0, state = 0, param = 0;
  for (size_t g = 0; g < sys->groups; g++) {
    rc_group_t *grp = &sys->group[g];
    if (grp->units == 0 || grp->units > RC_MAX_GROUP_UNITS) {
      *why = "a group needs 1 to 8 units";
      return RC_E_INVALID_ARG;
    }
    if (grp->kind == NULL || grp->stage >= sys->stages) {
      *why = "a group without a kind or stage";
      return RC_E_INVALID_ARG;
    }
    if (unit + grp->units > RC_MAX_UNITS) {
      *why = "more than 16 units in all";
      return RC_E_INVALID_ARG;
    }
    if (state + grp->units * grp->kind->states > RC_MAX_STATE_DIM ||
        param + grp->units * grp->kind->params > RC_MAX_PARAM_DIM) {
      *why = "more than 32 state or 32 parameter dimensions in all";
      return RC_E_INVALID_ARG;
    }
    grp->first_unit = unit;
    for (size_t k = 0; k < grp->units; k++, unit++) {
      sys->unit[unit].group = g;
      sys->unit[unit].state_dim = state;
      sys->unit[unit].param_dim = param;
      state += grp->kind->states;
      param += grp->kind->params;
    }
  }
  sys->units = unit;
  sys->state_dim = state;
  sys->param_dim = param;
  return RC_OK;
}

rc_status_t rc_system_layout(rc_system_t *sys, const char **why) {
  const char *dummy = NULL;
  why = why ? why : &dummy;
  if (sys == NULL || sys->groups == 0 || sys->groups > RC_MAX_GROUPS) {
    *why = "a system needs 1 to 4 groups";
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = check_chain(sys, why);
  if (st == RC_OK) {
    st = number_units(sys, why);
  }
  if (st != RC_OK) {
    return st;
  }
  size_t total = 1;
  for (size_t g = 0; g < sys->groups; g++) {
    total *= ((size_t)1 << sys->group[g].units) - 1;
    if (total > RC_MAX_CONFIGURATIONS) {
      *why = "more than 1024 configurations: restrict them with an allowed list";
      return RC_E_INVALID_ARG;
    }
  }
  /* Mixed-radix count, first group most significant, subsets from mask 1. */
  for (size_t c = 0; c < total; c++) {
    size_t rest = c;
    for (size_t g = sys->groups; g-- > 0;) {
      const size_t subsets = ((size_t)1 << sys->group[g].units) - 1;
      sys->configuration[c].subset[g] = (uint8_t)(rest % subsets + 1);
      rest /= subsets;
    }
    for (size_t g = sys->groups; g < RC_MAX_GROUPS; g++) {
      sys->configuration[c].subset[g] = 0;
    }
  }
  sys->configurations = total;
  memset(sys->maintenance, 0, sizeof sys->maintenance);
  return RC_OK;
}

rc_status_t rc_system_restrict(rc_system_t *sys, const unsigned char *keep) {
  if (sys == NULL || keep == NULL) {
    return RC_E_INVALID_ARG;
  }
  size_t kept = 0;
  for (size_t c = 0; c < sys->configurations; c++) {
    kept += keep[c] != 0;
  }
  if (kept == 0) {
    return RC_E_INVALID_ARG;
  }
  size_t out = 0;
  for (size_t c = 0; c < sys->configurations; c++) {
    if (keep[c]) {
      sys->configuration[out++] = sys->configuration[c];
    }
  }
  /* Zero what was left behind, so that equal systems compare equal bytewise. */
  memset(&sys->configuration[out], 0, (sys->configurations - out) * sizeof sys->configuration[0]);
  sys->configurations = out;
  return RC_OK;
}

int rc_system_find_unit(const rc_system_t *sys, const char *name) {
  for (size_t u = 0; sys != NULL && name != NULL && u < sys->units; u++) {
    if (strcmp(sys->unit[u].name, name) == 0) {
      return (int)u;
    }
  }
  return -1;
}

int rc_system_find_group(const rc_system_t *sys, const char *name) {
  for (size_t g = 0; sys != NULL && name != NULL && g < sys->groups; g++) {
    if (strcmp(sys->group[g].name, name) == 0) {
      return (int)g;
    }
  }
  return -1;
}

int rc_system_runs(const rc_system_t *sys, size_t c, size_t unit) {
  assert(sys != NULL && c < sys->configurations && unit < sys->units);
  const rc_unit_t *u = &sys->unit[unit];
  const size_t k = unit - sys->group[u->group].first_unit;
  return (sys->configuration[c].subset[u->group] >> k) & 1u;
}

int rc_system_allowed(const rc_system_t *sys, size_t c, size_t step) {
  if (sys == NULL || c >= sys->configurations || step >= RC_MAX_STEPS) {
    return 0;
  }
  for (size_t u = 0; u < sys->units; u++) {
    if (((sys->maintenance[u] >> step) & 1u) && rc_system_runs(sys, c, u)) {
      return 0;
    }
  }
  return 1;
}

size_t rc_system_allowed_list(const rc_system_t *sys, size_t step, uint16_t *out) {
  assert(sys != NULL && out != NULL);
  size_t count = 0;
  for (size_t c = 0; c < sys->configurations; c++) {
    if (rc_system_allowed(sys, c, step)) {
      out[count++] = (uint16_t)c;
    }
  }
  return count;
}

static size_t running_units(const rc_system_t *sys, size_t c) {
  size_t n = 0;
  for (size_t u = 0; u < sys->units; u++) {
    n += (size_t)rc_system_runs(sys, c, u);
  }
  return n;
}

int rc_system_standard(const rc_system_t *sys) {
  assert(sys != NULL);
  for (size_t c = 0; c < sys->configurations; c++) {
    if (running_units(sys, c) == sys->units) {
      return (int)c;
    }
  }
  return -1;
}

int rc_system_fallback(const rc_system_t *sys, size_t step) {
  assert(sys != NULL);
  int best = -1;
  size_t best_units = 0;
  for (size_t c = 0; c < sys->configurations; c++) {
    const size_t n = running_units(sys, c);
    if (rc_system_allowed(sys, c, step) && n > best_units) {
      best = (int)c;
      best_units = n;
    }
  }
  return best;
}

char *rc_system_configuration_name(const rc_system_t *sys, size_t c, char *buf, size_t size) {
  assert(sys != NULL && buf != NULL && size > 0);
  size_t len = 0;
  buf[0] = '\0';
  if (c >= sys->configurations) {
    snprintf(buf, size, "none");
    return buf;
  }
  for (size_t g = 0; g < sys->groups; g++) {
    const rc_group_t *grp = &sys->group[g];
    int first = 1;
    for (size_t k = 0; k < grp->units; k++) {
      if (!((sys->configuration[c].subset[g] >> k) & 1u)) {
        continue;
      }
      const char *sep = first ? (g > 0 ? "/" : "") : "+";
      int n = snprintf(buf + len, size - len, "%s%s", sep, sys->unit[grp->first_unit + k].name);
      len = (n < 0 || (size_t)n >= size - len) ? size - 1 : len + (size_t)n;
      first = 0;
    }
  }
  return buf;
}

static const char *skip_space(const char *s) {
  while (*s == ' ' || *s == '\t') {
    s++;
  }
  return s;
}

/* Read one unit name at *s into name (at most RC_NAME_MAX - 1 characters of
 * letters, digits, '_' and '-'); 0 when there is none or it is too long. */
static int read_name(const char **s, char name[RC_NAME_MAX]) {
  const char *p = skip_space(*s);
  size_t n = 0;
  while (isalnum((unsigned char)p[n]) || p[n] == '_' || p[n] == '-') {
    if (n + 1 >= RC_NAME_MAX) {
      return 0;
    }
    name[n] = p[n];
    n++;
  }
  name[n] = '\0';
  *s = skip_space(p + n);
  return n > 0;
}

rc_status_t rc_system_configuration_subsets(const rc_system_t *sys, const char *text,
                                            rc_configuration_t *out, const char **why) {
  const char *dummy = NULL;
  why = why ? why : &dummy;
  if (sys == NULL || text == NULL || out == NULL) {
    *why = "no configuration";
    return RC_E_INVALID_ARG;
  }
  rc_configuration_t cfg;
  memset(&cfg, 0, sizeof cfg);
  const char *s = text;
  size_t g = 0;
  for (;;) {
    char name[RC_NAME_MAX];
    if (!read_name(&s, name)) {
      *why = "expected a unit name";
      return RC_E_PARSE;
    }
    int u = rc_system_find_unit(sys, name);
    if (u < 0) {
      *why = "unknown unit";
      return RC_E_PARSE;
    }
    const rc_unit_t *unit = &sys->unit[u];
    if (unit->group != g) {
      *why = "units must be named group by group, in order, groups separated by '/'";
      return RC_E_PARSE;
    }
    cfg.subset[g] |= (uint8_t)(1u << (u - (int)sys->group[g].first_unit));
    if (*s == '+') {
      s++;
    } else if (*s == '/') {
      s++, g++;
      if (g >= sys->groups) {
        *why = "more groups than the system has";
        return RC_E_PARSE;
      }
    } else if (*s == '\0') {
      break;
    } else {
      *why = "expected '+', '/' or the end";
      return RC_E_PARSE;
    }
  }
  if (g + 1 != sys->groups) {
    *why = "every group needs at least one running unit";
    return RC_E_PARSE;
  }
  *out = cfg;
  return RC_OK;
}

int rc_system_configuration_index(const rc_system_t *sys, const rc_configuration_t *cfg) {
  for (size_t c = 0; sys != NULL && cfg != NULL && c < sys->configurations; c++) {
    if (memcmp(sys->configuration[c].subset, cfg->subset, sizeof cfg->subset) == 0) {
      return (int)c;
    }
  }
  return -1;
}

rc_status_t rc_system_configuration_parse(const rc_system_t *sys, const char *text, int *index) {
  rc_configuration_t cfg;
  if (index == NULL) {
    return RC_E_INVALID_ARG;
  }
  rc_status_t st = rc_system_configuration_subsets(sys, text, &cfg, NULL);
  if (st != RC_OK) {
    return st;
  }
  int c = rc_system_configuration_index(sys, &cfg);
  if (c < 0) {
    return RC_E_NOT_FOUND;
  }
  *index = c;
  return RC_OK;
}

/* --- Fingerprint (FNV-1a, 64 bits) --- */

static uint64_t fnv_bytes(uint64_t h, const void *data, size_t n) {
  const unsigned char *p = data;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

static uint64_t fnv_double(uint64_t h, double x) { return fnv_bytes(h, &x, sizeof x); }

static uint64_t fnv_size(uint64_t h, size_t x) {
  const uint64_t v = (uint64_t)x;
  return fnv_bytes(h, &v, sizeof v);
}

/* Non-zero when a key holds a prior, an initial state or a reading's
 * noise: what the particles carry or the monitor uses, not the model the
 * planner steps. */
static int particle_key(const rc_kind_t *kind, const rc_kind_key_t *k) {
  for (size_t d = 0; d < kind->states; d++) {
    if (k->offset == kind->state[d].initial_offset ||
        (kind->state[d].reading != RC_READING_NONE && k->offset == kind->state[d].noise_offset)) {
      return 1;
    }
  }
  for (size_t d = 0; d < kind->params; d++) {
    if (k->offset == kind->param[d].mean_offset || k->offset == kind->param[d].sd_offset) {
      return 1;
    }
  }
  return 0;
}

/* A unit's name and its model keys' values, in table order (a list with its
 * length). */
static uint64_t fnv_unit(uint64_t h, const rc_system_t *sys, const rc_unit_t *u) {
  const rc_kind_t *kind = sys->group[u->group].kind;
  h = fnv_bytes(h, u->name, strlen(u->name) + 1);
  for (size_t i = 0; i < kind->keys; i++) {
    const rc_kind_key_t *k = &kind->key[i];
    if (particle_key(kind, k)) {
      continue;
    }
    size_t n = 1;
    if (k->max_len > 1) {
      memcpy(&n, u->model.bytes + k->count_offset, sizeof n);
      n = n < k->max_len ? n : k->max_len;
      h = fnv_size(h, n);
    }
    for (size_t j = 0; j < n; j++) {
      h = fnv_double(h, rc_kind_value(&u->model, k->offset + j * sizeof(double)));
    }
  }
  return h;
}

/* The reconfiguration constraints, only when some is set: a system without
 * them keeps the fingerprint it had before they existed. */
static uint64_t fnv_constraints(uint64_t h, const rc_system_t *sys) {
  int any = sys->max_switches != 0.0;
  for (size_t u = 0; u < sys->units; u++) {
    any |= sys->unit[u].min_on_steps != 0.0 || sys->unit[u].min_off_steps != 0.0;
  }
  if (!any) {
    return h;
  }
  for (size_t u = 0; u < sys->units; u++) {
    h = fnv_double(fnv_double(h, sys->unit[u].min_on_steps), sys->unit[u].min_off_steps);
  }
  return fnv_double(h, sys->max_switches);
}

uint64_t rc_system_fingerprint(const rc_system_t *sys) {
  assert(sys != NULL);
  uint64_t h = 0xcbf29ce484222325ULL;
  h = fnv_size(h, sys->groups);
  for (size_t g = 0; g < sys->groups; g++) {
    h = fnv_bytes(h, sys->group[g].name, strlen(sys->group[g].name) + 1);
    h = fnv_bytes(h, sys->group[g].kind->name, strlen(sys->group[g].kind->name) + 1);
    h = fnv_size(fnv_size(h, (size_t)sys->group[g].stage), sys->group[g].units);
  }
  for (size_t u = 0; u < sys->units; u++) {
    h = fnv_unit(h, sys, &sys->unit[u]);
  }
  h = fnv_size(h, sys->stages);
  for (size_t k = 0; k < sys->stages; k++) {
    const rc_stage_t *st = &sys->stage[k];
    h = fnv_bytes(h, st->name, strlen(st->name) + 1);
    h = fnv_bytes(h, st->unit, strlen(st->unit) + 1);
    h = fnv_double(fnv_double(h, st->efficiency), st->load);
  }
  h = fnv_size(h, sys->configurations);
  for (size_t c = 0; c < sys->configurations; c++) {
    h = fnv_bytes(h, sys->configuration[c].subset, sys->groups);
  }
  for (size_t u = 0; u < sys->units; u++) {
    h = fnv_bytes(h, &sys->maintenance[u], sizeof sys->maintenance[u]);
  }
  return fnv_constraints(h, sys);
}

const char *rc_system_dim_label(const rc_system_t *sys, int is_state, size_t dim, char *buf,
                                size_t size) {
  for (size_t u = 0; u < sys->units; u++) {
    const rc_unit_t *unit = &sys->unit[u];
    const rc_kind_t *kind = sys->group[unit->group].kind;
    const size_t first = is_state ? unit->state_dim : unit->param_dim;
    const size_t n = is_state ? kind->states : kind->params;
    if (dim >= first && dim < first + n) {
      snprintf(buf, size, "%s %s", unit->name,
               is_state ? kind->state[dim - first].label : kind->param[dim - first].label);
      return buf;
    }
  }
  snprintf(buf, size, "?");
  return buf;
}
