/* The best sequence per first configuration (explain.h): for each
 * configuration a return, whether it is exact, and the sequence, in flat
 * arrays of `configurations` entries (sequences RC_MAX_STEPS long). */
#include "explain.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "reconf/model.h" /* RC_MAX_STEPS: the search sees the model only */

#define ALIGN 64

struct rc_explain {
  size_t configurations;
  size_t horizon;
  double *total;      /* -INFINITY: no sequence yet */
  unsigned char *exact;
  uint16_t *actions;  /* configurations x RC_MAX_STEPS */
};

static size_t align_up(size_t x) { return (x + ALIGN - 1) / ALIGN * ALIGN; }

size_t rc_explain_bytes(size_t configurations) {
  return align_up(sizeof(struct rc_explain)) + align_up(configurations * sizeof(double)) +
         align_up(configurations) + align_up(configurations * RC_MAX_STEPS * sizeof(uint16_t)) +
         4 * ALIGN;
}

rc_explain_t *rc_explain_create(size_t configurations, rc_arena_t *arena) {
  rc_explain_t *ex = rc_arena_alloc(arena, sizeof *ex, ALIGN);
  if (ex == NULL) {
    return NULL;
  }
  ex->configurations = configurations;
  ex->horizon = 0;
  ex->total = rc_arena_alloc(arena, configurations * sizeof(double), ALIGN);
  ex->exact = rc_arena_alloc(arena, configurations, ALIGN);
  ex->actions = rc_arena_alloc(arena, configurations * RC_MAX_STEPS * sizeof(uint16_t), ALIGN);
  if (ex->total == NULL || ex->exact == NULL || ex->actions == NULL) {
    return NULL;
  }
  rc_explain_reset(ex, 0);
  return ex;
}

void rc_explain_reset(rc_explain_t *ex, size_t horizon) {
  assert(ex != NULL && horizon <= RC_MAX_STEPS);
  ex->horizon = horizon;
  for (size_t c = 0; c < ex->configurations; c++) {
    ex->total[c] = -INFINITY;
    ex->exact[c] = 0;
  }
}

void rc_explain_record(rc_explain_t *ex, const uint16_t *actions, double total, int exact) {
  assert(ex != NULL && actions != NULL && ex->horizon > 0);
  const size_t c = actions[0];
  assert(c < ex->configurations);
  const int better = exact ? !ex->exact[c] || total > ex->total[c]
                           : !ex->exact[c] && total > ex->total[c];
  if (!better) {
    return;
  }
  ex->total[c] = total;
  ex->exact[c] = exact != 0;
  memcpy(ex->actions + c * RC_MAX_STEPS, actions, ex->horizon * sizeof *actions);
}

const uint16_t *rc_explain_sequence(const rc_explain_t *ex, size_t c) {
  assert(ex != NULL && c < ex->configurations);
  return isfinite(ex->total[c]) ? ex->actions + c * RC_MAX_STEPS : NULL;
}

int rc_explain_exact(const rc_explain_t *ex, size_t c) {
  assert(ex != NULL && c < ex->configurations);
  return ex->exact[c];
}
