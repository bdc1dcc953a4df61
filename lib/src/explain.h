/* The best sequence the planner evaluated for each first configuration:
 * the bookkeeping behind rc_planner_root_alternatives (planner.h). A
 * sequence whose return is exact (replayed on every particle) replaces one
 * whose return is an estimate (rollout particles), never the other way
 * round; among equals the higher return wins. Carved from the planner's
 * arena at create, so recording allocates nothing. Private to the
 * planner. */
#ifndef RECONF_EXPLAIN_H
#define RECONF_EXPLAIN_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/arena.h"

typedef struct rc_explain rc_explain_t;

/* Bytes rc_explain_create needs for `configurations` configurations. */
size_t rc_explain_bytes(size_t configurations);

/* Carve it from `arena`; NULL when it does not fit. */
rc_explain_t *rc_explain_create(size_t configurations, rc_arena_t *arena);

/* Forget every sequence (at the start of a search of `horizon` steps). */
void rc_explain_reset(rc_explain_t *ex, size_t horizon);

/* Offer actions[0..horizon-1] with return `total` (exact or not). */
void rc_explain_record(rc_explain_t *ex, const uint16_t *actions, double total, int exact);

/* The sequence kept for first configuration c, or NULL when none was
 * offered. */
const uint16_t *rc_explain_sequence(const rc_explain_t *ex, size_t c);

/* Whether that sequence's return is exact. */
int rc_explain_exact(const rc_explain_t *ex, size_t c);

#endif
