/* Private helpers shared by the files of src/ (src/common.c): allocation through the body's
 * allocator, messages, and the small inline loops of the hot paths. Every name with external
 * linkage starts with fbf__ (hidden from the shared library by -fvisibility=hidden, and prefixed
 * in the static one). */
#ifndef FBF_COMMON_H
#define FBF_COMMON_H

#include "fiberfluid.h"

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

/* The allocator to use: *a, or malloc/free when a is NULL or incomplete. */
fbf_allocator fbf__allocator_or_default(const fbf_allocator *a);

/* size bytes from a, NULL on failure or when count*size overflows. Zeroed memory. */
void *fbf__calloc(const fbf_allocator *a, size_t count, size_t size);
void fbf__free(const fbf_allocator *a, void *ptr);
/* out's arrays for nv vertices and nt triangles from al (zeroed); on failure *out is zeroed. */
fbf_status fbf__mesh_alloc(const fbf_allocator *al, int nv, int nt, fbf_mesh *out);

/* snprintf into buf[0..size-1] when buf is not NULL (size 0 is allowed). */
#if defined(__GNUC__)
#define FBF__PRINTF_LIKE __attribute__((format(printf, 3, 4)))
#else
#define FBF__PRINTF_LIKE
#endif
void fbf__message(char *buf, size_t size, const char *format, ...) FBF__PRINTF_LIKE;
/* fbf__message with a va_list. */
void fbf__vmessage(char *buf, size_t size, const char *format, va_list ap);

/* Unroll the next loop fully (its trip count is a constant), so that GCC and Clang vectorise it. */
#if defined(__clang__)
#define FBF__UNROLL _Pragma("unroll")
#elif defined(__GNUC__) && __GNUC__ >= 8
#define FBF__UNROLL _Pragma("GCC unroll 16")
#else
#define FBF__UNROLL
#endif

/* The pairwise sum of 8 partial sums s[0..7]. */
static inline double fbf__sum8(const double *s)
{
    return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
}

/* x[j] * y[j] summed over j in [j0, j1) in 8 partial sums (j0 + 8b + t into sum t, the rest into
 * sum 0), added pairwise: vectorisable, and no chain of dependent additions. Inline: the LU
 * back-substitution calls it once per row. */
static inline double fbf__dot(const double *x, const double *y, int j0, int j1)
{
    double s[8] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    int j, t;
    for (j = j0; j + 8 <= j1; j += 8) {
        FBF__UNROLL
        for (t = 0; t < 8; t++) s[t] += x[j + t] * y[j + t];
    }
    for (; j < j1; j++) s[0] += x[j] * y[j];
    return fbf__sum8(s);
}

/* Inline: the hot loops of a step check thousands of values. */
static inline int fbf__is_finite(double x) { return isfinite(x) != 0; }

/* The shift s that puts block + s + 1 on a 64-byte boundary (s in 0..7), for 1-based rows and
 * vectors whose element 1 starts a cache line; block must come from fbf__calloc with 8 doubles
 * to spare. */
static inline size_t fbf__align64_shift(const double *block)
{
    return (15 - ((uintptr_t)block / sizeof(double)) % 8) % 8;
}

/* *count += delta, returning the new value: atomic with GCC and Clang (the reference counts of
 * what copies of a body share: the model, src/model.h, and BLOCK's factor, fbf_body_clone);
 * plain elsewhere, where a body and its copies must be made and destroyed on one thread. */
static inline long fbf__refcount_add(long *count, long delta)
{
#if defined(__GNUC__) || defined(__clang__)
    return __atomic_add_fetch(count, delta, __ATOMIC_ACQ_REL);
#else
    return *count += delta;
#endif
}

/* *count, read atomically where fbf__refcount_add is atomic. */
static inline long fbf__refcount_get(const long *count)
{
#if defined(__GNUC__) || defined(__clang__)
    return __atomic_load_n(count, __ATOMIC_ACQUIRE);
#else
    return *count;
#endif
}

#endif
