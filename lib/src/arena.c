#include "reconf/arena.h"

#include <assert.h>
#include <stdint.h>

void rc_arena_init(rc_arena_t *arena, void *mem, size_t size) {
  assert(arena != NULL);
  arena->base = mem;
  arena->size = mem ? size : 0;
  arena->used = 0;
}

static size_t aligned_offset(const rc_arena_t *arena, size_t align) {
  uintptr_t at = (uintptr_t)(arena->base + arena->used);
  uintptr_t pad = (align - (at & (align - 1))) & (align - 1);
  return arena->used + (size_t)pad;
}

void *rc_arena_alloc(rc_arena_t *arena, size_t bytes, size_t align) {
  assert(arena != NULL);
  assert(align != 0 && (align & (align - 1)) == 0);
  size_t start = aligned_offset(arena, align);
  if (start > arena->size || bytes > arena->size - start) {
    return NULL;
  }
  arena->used = start + bytes;
  return arena->base + start;
}

size_t rc_arena_remaining(const rc_arena_t *arena, size_t align) {
  assert(arena != NULL);
  size_t start = aligned_offset(arena, align);
  return start >= arena->size ? 0 : arena->size - start;
}
