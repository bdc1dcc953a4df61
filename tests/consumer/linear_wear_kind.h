/* The kind of linear_wear_kind.c (docs/kinds.md). */
#ifndef LINEAR_WEAR_KIND_H
#define LINEAR_WEAR_KIND_H

#include <reconf/kind.h>

extern const rc_kind_t linear_wear_kind;

#endif
