/* The LCM wire layout of every reconf message type, and a check of raw
 * packet bytes against it that runs before any lcm-gen decoder does.
 *
 * lcm-gen 1.3.1's decoders trust what they read: they compute 8 * count in
 * an int (a count of 0x10000000 passes their length check and they read far
 * past the packet), malloc and memcpy a string of length -1 into NULL, read
 * a zero-length or unterminated string past its end, and accept trailing
 * bytes. rc_wire_check walks the bytes once, without allocating, and
 * accepts them only when lcm-gen's decoder will read exactly them: the
 * 8-byte type hash is the generated type's, every integer that sizes an
 * array is inside its bounds and every array fits in what is left, every
 * string has a length of 1..its maximum bytes, ends in its only NUL and
 * fits, every boolean is 0 or 1, and no byte is left over. */
#ifndef RECONF_WIRE_H
#define RECONF_WIRE_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/status.h"

/* The largest packet any type is checked for (lcm-gen's decoders take the
 * length as an int). */
#define RC_WIRE_MAX_BYTES ((size_t)INT32_MAX)
/* The most fields a type has. */
#define RC_WIRE_MAX_FIELDS 64
/* The longest free text (decision status_text, status last_error),
 * NUL included. */
#define RC_WIRE_TEXT_MAX 1024

typedef enum {
  RC_WIRE_INT8,
  RC_WIRE_INT16,
  RC_WIRE_INT32,
  RC_WIRE_INT64,
  RC_WIRE_DOUBLE,
  RC_WIRE_BOOLEAN,
  RC_WIRE_STRING,
} rc_wire_kind_t;

/* One field, in wire order. An array names the earlier integer fields that
 * size it (dim[0] outermost; NULL where it has fewer dimensions). An integer
 * field with `bounded` set must lie in min..max (every field that sizes an
 * array is bounded); a string field is 1..max bytes on the wire, its NUL
 * included. A bounded field with `zero_or` set must also be 0 or the value
 * of that earlier field (a health estimate's weight_count). */
typedef struct {
  const char *name;
  rc_wire_kind_t kind;
  const char *dim[2];
  int bounded;
  int64_t min, max;
  const char *zero_or;
} rc_wire_field_t;

typedef struct {
  const char *name; /* "reconf.mission_t" */
  int64_t (*hash)(void); /* lcm-gen's __<type>_get_hash */
  const rc_wire_field_t *field;
  size_t fields;
} rc_wire_type_t;

/* The four message types, with the daemon's limits (the health estimate's
 * particle_count and weight_count up to RC_MAX_PARTICLES; rc_wire_check's
 * `max_override` narrows them). */
extern const rc_wire_type_t rc_wire_health_estimate;
extern const rc_wire_type_t rc_wire_mission;
extern const rc_wire_type_t rc_wire_decision;
extern const rc_wire_type_t rc_wire_status;
extern const rc_wire_type_t rc_wire_advice; /* docs/advice.md */

/* A bound narrowed at run time: field `name`'s max becomes `max`. */
typedef struct {
  const char *name;
  int64_t max;
} rc_wire_override_t;

/* The integer fields of a checked packet, by field index (other kinds 0). */
typedef struct {
  int64_t value[RC_WIRE_MAX_FIELDS];
} rc_wire_values_t;

/* Check `size` raw bytes against `type` (with `overrides`, `override_count`
 * of them, NULL/0 for none). RC_OK when lcm-gen's decoder will read exactly
 * these bytes; then `values` (may be NULL) holds the integer fields.
 * Otherwise RC_E_INVALID_ARG and `why` names the type, the field and what
 * is wrong, e.g. "reconf.mission_t: speed_count 268435456 outside 0..64". */
rc_status_t rc_wire_check(const rc_wire_type_t *type, const void *data, size_t size,
                          const rc_wire_override_t *overrides, size_t override_count,
                          rc_wire_values_t *values, char *why, size_t why_size);

/* The index of field `name` in `type`, or -1. */
int rc_wire_field_index(const rc_wire_type_t *type, const char *name);

#endif
