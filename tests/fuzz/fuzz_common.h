/* Shared by the libFuzzer targets of tests/fuzz/: a failing check, a counting allocator that can
 * fail one chosen allocation, and finiteness and bit-equality helpers. Header-only (static). */
#ifndef FBF_FUZZ_COMMON_H
#define FBF_FUZZ_COMMON_H

#include "fiberfluid.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A broken promise of the API: say which, then abort (libFuzzer saves the input as crash-*). */
#define FUZZ_CHECK(cond, ...)                                                                    \
    do {                                                                                          \
        if (!(cond)) {                                                                            \
            fprintf(stderr, "%s:%d: check failed: %s\n  ", __FILE__, __LINE__, #cond);           \
            fprintf(stderr, __VA_ARGS__);                                                         \
            fputc('\n', stderr);                                                                  \
            abort();                                                                              \
        }                                                                                         \
    } while (0)

/* Counts allocations (count, from 1) and the blocks still live; fails allocation number fail_at
 * (0: none) once, and records that it did (hit). */
typedef struct fuzz_alloc {
    long count;
    long live;
    long fail_at;
    int hit;
} fuzz_alloc;

static void *fuzz_alloc_fn(size_t size, void *user)
{
    fuzz_alloc *a = user;
    void *p;
    a->count++;
    if (a->fail_at && a->count == a->fail_at) {
        a->hit = 1;
        return NULL;
    }
    p = malloc(size ? size : 1);
    if (p) a->live++;
    return p;
}

static void fuzz_free_fn(void *ptr, void *user)
{
    fuzz_alloc *a = user;
    if (!ptr) return;
    a->live--;
    free(ptr);
}

static fbf_allocator fuzz_allocator(fuzz_alloc *a)
{
    fbf_allocator al;
    al.alloc = fuzz_alloc_fn;
    al.free = fuzz_free_fn;
    al.user = a;
    return al;
}

/* The index of the first non-finite value of x[0..n-1], or -1. */
static long fuzz_first_non_finite(const double *x, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!isfinite(x[i])) return (long)i;
    return -1;
}

static int fuzz_same_bits(const void *a, const void *b, size_t bytes)
{
    return bytes == 0 || memcmp(a, b, bytes) == 0;
}

static int fuzz_known_status(fbf_status st)
{
    return st >= FBF_OK && st <= FBF_E_DIVERGED;
}

/* Is every byte of *p zero? */
static int fuzz_all_zero(const void *p, size_t bytes)
{
    const unsigned char *c = p;
    size_t i;
    for (i = 0; i < bytes; i++)
        if (c[i]) return 0;
    return 1;
}

#endif
