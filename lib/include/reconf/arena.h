/* A bump allocator over one caller-supplied block: everything the planner
 * needs is carved from it once, at create, and never freed piecewise. */
#ifndef RECONF_ARENA_H
#define RECONF_ARENA_H

#include <stddef.h>

typedef struct {
  unsigned char *base;
  size_t size;
  size_t used;
} rc_arena_t;

/* Use `size` bytes at `mem` (caller keeps ownership). */
void rc_arena_init(rc_arena_t *arena, void *mem, size_t size);

/* `bytes` bytes aligned to `align` (a power of two), or NULL when the arena
 * cannot hold them (the arena is then unchanged). */
void *rc_arena_alloc(rc_arena_t *arena, size_t bytes, size_t align);

/* Bytes still available at alignment `align`. */
size_t rc_arena_remaining(const rc_arena_t *arena, size_t align);

#endif
