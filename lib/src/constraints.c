/* Reconfiguration constraints (reconf/constraints.h, docs/constraints.md).
 *
 * 1. rc_constraints_from_system turns a system's keys into a rule table:
 *    per configuration the mask of its running units, per unit its minimum
 *    on and off runs, and the switch budget.
 * 2. A history (the previous configuration, the switches so far, each
 *    unit's run in its current state) decides what the next step permits;
 *    pushing a configuration moves it on by one step.
 * 3. Filtering a step's allowed list by the history gives what a policy may
 *    choose; when the rules leave nothing, maintenance wins and the whole
 *    list stays (so a step is never lost to the constraints alone).
 * Everything is O(units) per configuration checked and allocates nothing. */
#include "reconf/constraints.h"

#include <assert.h>
#include <string.h>

static uint8_t whole_steps(double x) {
  return x >= 1.0 ? (uint8_t)(x > RC_MAX_STEPS ? RC_MAX_STEPS : x) : 0u;
}

int rc_constraints_any(const rc_system_t *sys) {
  assert(sys != NULL && sys->units <= RC_MAX_UNITS);
  int any = whole_steps(sys->max_switches) > 0;
  for (size_t u = 0; u < sys->units; u++) {
    any |= whole_steps(sys->unit[u].min_on_steps) > 1 || whole_steps(sys->unit[u].min_off_steps) > 1;
  }
  return any;
}

void rc_constraints_from_system(rc_constraints_t *k, const rc_system_t *sys) {
  assert(k != NULL && sys != NULL && sys->units <= RC_MAX_UNITS);
  memset(k, 0, sizeof *k);
  k->units = sys->units;
  k->configurations = sys->configurations;
  k->max_switches = whole_steps(sys->max_switches);
  for (size_t u = 0; u < sys->units; u++) {
    k->min_on[u] = whole_steps(sys->unit[u].min_on_steps);
    k->min_off[u] = whole_steps(sys->unit[u].min_off_steps);
  }
  k->active = rc_constraints_any(sys);
  for (size_t c = 0; c < sys->configurations; c++) {
    for (size_t u = 0; u < sys->units; u++) {
      k->on[c] |= rc_system_runs(sys, c, u) ? (uint16_t)(1u << u) : 0u;
    }
  }
}

void rc_history_start(rc_history_t *h, int last) {
  assert(h != NULL);
  h->last = last;
  h->switches = 0;
  memset(h->run, RC_RUN_LONG, sizeof h->run);
}

int rc_constraints_permits(const rc_constraints_t *k, const rc_history_t *h, int c) {
  assert(k != NULL && h != NULL);
  if (!k->active || h->last < 0 || c == h->last) {
    return 1; /* staying changes no unit and is no switch */
  }
  assert(c >= 0 && (size_t)c < k->configurations && (size_t)h->last < k->configurations);
  if (k->max_switches > 0 && h->switches >= k->max_switches) {
    return 0;
  }
  const unsigned was = k->on[h->last], now = k->on[c];
  for (size_t u = 0; u < k->units; u++) {
    const unsigned before = (was >> u) & 1u, after = (now >> u) & 1u;
    if (before != after && h->run[u] < (before ? k->min_on[u] : k->min_off[u])) {
      return 0;
    }
  }
  return 1;
}

void rc_history_push(const rc_constraints_t *k, rc_history_t *h, int c) {
  assert(k != NULL && h != NULL);
  if (c < 0) {
    const unsigned switches = h->switches;
    rc_history_start(h, -1);
    h->switches = switches;
    return;
  }
  if (h->last >= 0 && c != h->last) {
    h->switches++;
  }
  const unsigned was = h->last >= 0 ? k->on[h->last] : k->on[c], now = k->on[c];
  for (size_t u = 0; u < k->units; u++) {
    const int same = ((was >> u) & 1u) == ((now >> u) & 1u);
    h->run[u] = !same ? 1u : h->run[u] < RC_RUN_LONG ? (uint8_t)(h->run[u] + 1u) : RC_RUN_LONG;
  }
  h->last = c;
}

size_t rc_constraints_filter(const rc_constraints_t *k, const rc_history_t *h,
                             const uint16_t *allowed, size_t count, uint16_t *out) {
  assert(k != NULL && h != NULL && (count == 0 || (allowed != NULL && out != NULL)));
  size_t kept = 0;
  for (size_t i = 0; i < count; i++) {
    if (rc_constraints_permits(k, h, allowed[i])) {
      out[kept++] = allowed[i];
    }
  }
  if (kept == 0 && count > 0) { /* maintenance wins */
    memmove(out, allowed, count * sizeof *out);
    kept = count;
  }
  return kept;
}

static int listed(const uint16_t *allowed, size_t count, int c) {
  for (size_t i = 0; i < count; i++) {
    if (allowed[i] == c) {
      return 1;
    }
  }
  return 0;
}

/* Non-zero when some configuration of the list is permitted. */
static int any_permitted(const rc_constraints_t *k, const rc_history_t *h,
                         const uint16_t *allowed, size_t count) {
  for (size_t i = 0; i < count; i++) {
    if (rc_constraints_permits(k, h, allowed[i])) {
      return 1;
    }
  }
  return 0;
}

int rc_constraints_admits(const rc_constraints_t *k, const rc_history_t *h,
                          const uint16_t *allowed, size_t count, int c) {
  if (!listed(allowed, count, c)) {
    return 0;
  }
  return rc_constraints_permits(k, h, c) || !any_permitted(k, h, allowed, count);
}

int rc_constraints_pick(const rc_constraints_t *k, const rc_history_t *h,
                        const uint16_t *allowed, size_t count, int preferred) {
  if (count == 0) {
    return -1;
  }
  if (preferred >= 0 && rc_constraints_admits(k, h, allowed, count, preferred)) {
    return preferred;
  }
  if (h->last >= 0 && rc_constraints_admits(k, h, allowed, count, h->last)) {
    return h->last;
  }
  for (size_t i = 0; i < count; i++) {
    if (rc_constraints_admits(k, h, allowed, count, allowed[i])) {
      return allowed[i];
    }
  }
  assert(0 && "some configuration is always admitted");
  return allowed[0];
}

int rc_constraints_sequence_ok(const rc_constraints_t *k, const rc_history_t *h,
                               const uint16_t *seq, size_t len, const uint16_t *const *allowed,
                               const size_t *count) {
  rc_history_t cur = *h;
  for (size_t d = 0; d < len; d++) {
    if (!rc_constraints_admits(k, &cur, allowed[d], count[d], seq[d])) {
      return 0;
    }
    rc_history_push(k, &cur, seq[d]);
  }
  return 1;
}

size_t rc_constraints_repair(const rc_constraints_t *k, const rc_history_t *h, uint16_t *seq,
                             size_t len, const uint16_t *const *allowed, const size_t *count) {
  rc_history_t cur = *h;
  size_t changed = 0;
  for (size_t d = 0; d < len; d++) {
    const int c = rc_constraints_pick(k, &cur, allowed[d], count[d], seq[d]);
    assert(c >= 0);
    changed += c != seq[d];
    seq[d] = (uint16_t)c;
    rc_history_push(k, &cur, c);
  }
  return changed;
}
