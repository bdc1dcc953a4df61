/* Kinds and their registry (kind.h). A table is checked once, when it is
 * added, so that the parser and the chain can trust its offsets and
 * functions afterwards. */
#include "reconf/kind.h"

#include "reconf/system.h" /* the stage names a kind delivers to */

#include <string.h>

double rc_kind_state_wear(const rc_kind_t *kind, const rc_kind_block_t *block, size_t d,
                          double value) {
  double fresh = 0.0, failed = 1.0;
  if (kind->wear_range == NULL || !kind->wear_range(block, d, &fresh, &failed)) {
    return 0.0;
  }
  return (value - fresh) / (failed - fresh);
}

double rc_kind_unit_wear(const rc_kind_t *kind, const rc_kind_block_t *block, const double *x) {
  double worst = 0.0;
  for (size_t d = 0; d < kind->states; d++) {
    const double w = rc_kind_state_wear(kind, block, d, x[d]);
    worst = w > worst ? w : worst;
  }
  return worst;
}

void rc_kind_defaults(const rc_kind_t *kind, rc_kind_block_t *block) {
  if (kind->defaults != NULL) {
    kind->defaults(block);
  } else {
    *block = *kind->default_block;
  }
}

/* Non-zero when `n` doubles at `offset` lie inside the kind's block. */
static int fits(const rc_kind_t *kind, size_t offset, size_t n) {
  return offset % sizeof(double) == 0 && n <= kind->block_bytes / sizeof(double) &&
         offset <= kind->block_bytes - n * sizeof(double);
}

static int keys_valid(const rc_kind_t *kind, const char **why) {
  for (size_t i = 0; i < kind->keys; i++) {
    const rc_kind_key_t *k = &kind->key[i];
    if (k->name == NULL || k->name[0] == '\0' || k->unit == NULL || k->meaning == NULL) {
      *why = "a key without a name, unit or meaning";
      return 0;
    }
    if (k->max_len == 0 || !fits(kind, k->offset, k->max_len) ||
        (k->max_len > 1 && (k->count_offset % sizeof(size_t) != 0 ||
                            k->count_offset > kind->block_bytes - sizeof(size_t)))) {
      *why = "a key whose values or length lie outside the block";
      return 0;
    }
    if (!(k->lo >= 0.0) || !(k->hi >= k->lo)) {
      *why = "a key whose limits are not 0 <= lo <= hi";
      return 0;
    }
    for (size_t j = 0; j < i; j++) {
      if (strcmp(kind->key[j].name, k->name) == 0) {
        *why = "two keys of one name";
        return 0;
      }
    }
  }
  return 1;
}

static int dims_valid(const rc_kind_t *kind, const char **why) {
  for (size_t d = 0; d < kind->states; d++) {
    const rc_kind_state_t *s = &kind->state[d];
    if (s->label == NULL || s->unit == NULL || !fits(kind, s->initial_offset, 1) ||
        s->reading > RC_READING_LOG_NORMAL ||
        (s->reading != RC_READING_NONE && !fits(kind, s->noise_offset, 1))) {
      *why = "a state dimension without a label or unit, or with an offset outside the block";
      return 0;
    }
  }
  for (size_t d = 0; d < kind->params; d++) {
    const rc_kind_param_t *p = &kind->param[d];
    if (p->label == NULL || p->unit == NULL || !fits(kind, p->mean_offset, 1) ||
        !fits(kind, p->sd_offset, 1)) {
      *why = "a parameter dimension without a label or unit, or with an offset outside the block";
      return 0;
    }
  }
  return 1;
}

int rc_kind_valid(const rc_kind_t *kind, const char **why) {
  const char *dummy = NULL;
  why = why ? why : &dummy;
  if (kind == NULL || kind->name == NULL || kind->name[0] == '\0' ||
      strlen(kind->name) >= RC_KIND_NAME_MAX || kind->summary == NULL ||
      kind->capacity_unit == NULL || kind->capacity_unit[0] == '\0' ||
      strlen(kind->capacity_unit) >= RC_STAGE_UNIT_MAX || kind->delivers == NULL ||
      kind->delivers[0] == '\0' || strlen(kind->delivers) >= RC_NAME_MAX) {
    *why = "a kind needs a name (shorter than 24 characters), a summary, a capacity unit "
           "(shorter than 16) and the stage it delivers (a name shorter than 16)";
    return 0;
  }
  if (kind->block_bytes == 0 || kind->block_bytes > RC_KIND_BLOCK_BYTES ||
      kind->states == 0 || kind->states > RC_KIND_MAX_STATES || kind->state == NULL ||
      kind->params > RC_KIND_MAX_PARAMS || (kind->params > 0 && kind->param == NULL) ||
      kind->keys > RC_KIND_MAX_KEYS || (kind->keys > 0 && kind->key == NULL)) {
    *why = "a kind's block, states (1 to 8), parameters (0 to 8) or keys (up to 40) are out of "
           "bounds";
    return 0;
  }
  if ((kind->defaults == NULL && kind->default_block == NULL) || kind->check == NULL ||
      kind->rating == NULL || kind->capacity == NULL || kind->new_capacity == NULL || kind->worst_capacity == NULL || kind->step == NULL ||
      kind->point_step == NULL || (kind->create == NULL) != (kind->destroy == NULL)) {
    *why = "a kind lacks one of defaults (or a default block), check, rating, capacity, "
           "new_capacity, worst_capacity, step, point_step, or has create without destroy";
    return 0;
  }
  return dims_valid(kind, why) && keys_valid(kind, why);
}

const rc_kind_key_t *rc_kind_find_key(const rc_kind_t *kind, const char *name) {
  for (size_t i = 0; kind != NULL && name != NULL && i < kind->keys; i++) {
    if (strcmp(kind->key[i].name, name) == 0) {
      return &kind->key[i];
    }
  }
  return NULL;
}

void rc_kinds_builtin(rc_kinds_t *kinds) {
  *kinds = (rc_kinds_t){.count = 5,
                        .kind = {&rc_kind_boost_leak, &rc_kind_eccentricity, &rc_kind_battery_eol,
                                 &rc_kind_centrifugal_pump, &rc_kind_paris_crack}};
}

rc_status_t rc_kinds_add(rc_kinds_t *kinds, const rc_kind_t *kind, const char **why) {
  const char *dummy = NULL;
  why = why ? why : &dummy;
  if (kinds == NULL || !rc_kind_valid(kind, why)) {
    return RC_E_INVALID_ARG;
  }
  if (rc_kinds_find(kinds, kind->name) != NULL) {
    *why = "a kind of that name is registered already";
    return RC_E_INVALID_ARG;
  }
  if (kinds->count >= RC_KINDS_MAX) {
    *why = "the registry holds 16 kinds already";
    return RC_E_CAPACITY;
  }
  kinds->kind[kinds->count++] = kind;
  return RC_OK;
}

const rc_kind_t *rc_kinds_find(const rc_kinds_t *kinds, const char *name) {
  for (size_t i = 0; kinds != NULL && name != NULL && i < kinds->count; i++) {
    if (strcmp(kinds->kind[i]->name, name) == 0) {
      return kinds->kind[i];
    }
  }
  return NULL;
}
