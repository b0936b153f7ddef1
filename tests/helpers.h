/* Shared test helpers: a counting allocator that can fail the k-th allocation, mesh paths. */
#ifndef FBF_TEST_HELPERS_H
#define FBF_TEST_HELPERS_H

#include "fiberfluid.h"

#include <stddef.h>

typedef struct test_alloc {
    long calls;        /* allocations asked for so far */
    long fail_at;      /* 1-based call number that fails; 0 never fails */
    long live;         /* blocks allocated and not yet freed */
    size_t live_bytes; /* bytes in those blocks */
    size_t peak_bytes;
} test_alloc;

/* An fbf_allocator that counts into *state and fails call number state->fail_at. */
fbf_allocator test_allocator(test_alloc *state);

/* Full path of a file in the public mesh folder ($FBF_MESHES, default ../shared/meshes),
 * written into buf; returns buf. */
const char *test_mesh_path(const char *name, char *buf, size_t size);

#endif
