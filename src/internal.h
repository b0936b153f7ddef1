/* Private helpers shared by the files of src/. Every name with external linkage starts with
 * fbf__ (hidden from the shared library by -fvisibility=hidden, and prefixed in the static one). */
#ifndef FBF_INTERNAL_H
#define FBF_INTERNAL_H

#include "fiberfluid.h"

#include <math.h>
#include <stddef.h>

/* The allocator to use: *a, or malloc/free when a is NULL or incomplete. */
fbf_allocator fbf__allocator_or_default(const fbf_allocator *a);

/* size bytes from a, NULL on failure or when count*size overflows. Zeroed memory. */
void *fbf__calloc(const fbf_allocator *a, size_t count, size_t size);
void fbf__free(const fbf_allocator *a, void *ptr);

/* snprintf into buf[0..size-1] when buf is not NULL (size 0 is allowed). */
#if defined(__GNUC__)
#define FBF__PRINTF_LIKE __attribute__((format(printf, 3, 4)))
#else
#define FBF__PRINTF_LIKE
#endif
void fbf__message(char *buf, size_t size, const char *format, ...) FBF__PRINTF_LIKE;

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

/* Seconds of a monotonic clock (src/timer.c), for fbf_timings. */
double fbf__seconds(void);

struct fbf_paper;
/* B[i + d N] += rho * (h_i(a) - h_i(a_old)) * S_i,d with h_i(a) = a . s_i - min_j a . s_j, the
 * change of the hydrostatic pressure of Eq. 4 from acceleration a_old (NULL: none) to a (|a|
 * included, not normalised), in one pass for both. */
void fbf__add_pressure_load(const struct fbf_paper *p, const double a[3], const double *a_old,
                            double rho, double *B);

/* fbf_vector_A without its checks of the faces' indices and of the positions, for faces that
 * passed them (a non-finite position still fails: FBF_E_NOT_FINITE). */
fbf_status fbf__face_areas(struct fbf_paper *p);

/* Row i of the stiffness block K_d (d = 0, 1, 2 for x, y, z) without boundary conditions:
 * row[j] = -(w^d_ij + g_ij) for j != i (Eq. 6-7) and row[i] = the sum of the weights, for
 * j in 1..NVertex (every entry is written). FBF_E_BAD_MESH for two vertices at one place. */
fbf_status fbf__stiffness_row(const struct fbf_paper *p, int i, int d, double *row);

#endif
