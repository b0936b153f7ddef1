/* The kernels of the dense factorizations and solves (src/dense_kernels.c), shared by the paper's
 * LU (src/lu.c) and the dense Cholesky (src/cholesky.c). Every matrix is the paper's 1-based
 * row-pointer layout: rows a[1..n], column 0 unused (fbf_matrix_alloc, fbf__lower_alloc).
 *
 * The kernels are compiled once per instruction set: version 0 automatic, 1 baseline C, 2
 * AVX2+FMA, 3 AVX-512 (x86 with GCC or Clang; -DFBF_LU_NO_DISPATCH keeps only the baseline).
 * Allocates nothing. */
#ifndef FBF_DENSE_KERNELS_H
#define FBF_DENSE_KERNELS_H

#include "fiberfluid.h"

typedef struct fbf__dense_kernels fbf__dense_kernels;

/* The kernels of `version`; NULL when this build or CPU lacks it. */
const fbf__dense_kernels *fbf__dense_kernels_pick(int version);

/* Width of the panels factored column by column and of the triangles fbf__dense_trsm_small
 * solves; fbf__dense_split cuts blocks into multiples of it. */
enum { FBF__DENSE_PANEL = 8 };
/* w columns (or rows) split in two: the size of the first part, a multiple of FBF__DENSE_PANEL
 * when w / 2 is at least that. */
int fbf__dense_split(int w);

/* A22 -= L21 U12, in place:
 *     a[i][j] -= sum_{k0 <= k < k1} a[i][k] * a[k][j]   for i in [i0, i1), j in [j0, j1),
 * where the column range [k0, k1) lies left of [j0, j1) and the row range [k0, k1) above [i0, i1)
 * (the LU's update). */
void fbf__dense_update(const fbf__dense_kernels *k, double *const *a, int i0, int i1, int j0,
                       int j1, int k0, int k1);
/* A22 -= L21 L21^T on the lower triangle (the Cholesky's update):
 *     a[i][j] -= sum_{k0 <= k < k1} a[i][k] * a[j][k]   for i in [i0, i1), j in [j0, j1), j <= i,
 * where [k0, k1) lies left of [j0, j1). Reads and writes nothing above the diagonal. */
void fbf__dense_update_lower(const fbf__dense_kernels *k, double *const *a, int i0, int i1,
                             int j0, int j1, int k0, int k1);
/* Rows [k0, k1) (k1 - k0 <= FBF__DENSE_PANEL) of the columns [j0, j1) become L11^-1 times
 * themselves, L11 the unit lower triangle a[k0..k1-1][k0..k1-1]. */
void fbf__dense_trsm_small(const fbf__dense_kernels *k, double *const *a, int k0, int k1, int j0,
                           int j1);
/* Step j of the LU panel of columns [j0, je) on rows a[1..n]: column j of L (the rows below j
 * divided by the pivot a[j][j]) and the rank-1 update of the panel columns (j, je). Returns the
 * row of the largest |a[i][j+1]| below row j (the next pivot). */
int fbf__dense_eliminate(const fbf__dense_kernels *k, double *const *a, int n, int j, int j0,
                         int je);
/* max |a[i][j]| over the matrix (1 <= i, j <= n), or over its lower triangle (j <= i), into
 * *amax; FBF_E_NOT_FINITE for a NaN or an infinity there. */
fbf_status fbf__dense_scan(const fbf__dense_kernels *k, double *const *a, int n, double *amax);
fbf_status fbf__dense_scan_lower(const fbf__dense_kernels *k, double *const *a, int n,
                                 double *amax);

/* The multi-vector kernels of the Cholesky solves, on nr rows r[0..nr-1] and g <= FBF__SOLVE_G
 * vectors x[0..g-1] at once. nr == fbf__dense_solve_rows(k) makes one tile: each element of a
 * row is loaded once for a group of up to 3 vectors, each element of a vector once for the tile;
 * any other nr goes row by row (same results).
 *   dots:  the dot products r[q] . x[v] over [j0, j1) in 8 partial sums acc[8 (FBF__SOLVE_G q + v)
 *          + t] (added to): r[q][j0 + 8b + t] * x[v][j0 + 8b + t] goes to partial sum t for the
 *          full blocks of 8, the products of the last (j1 - j0) % 8 elements to partial sum 0, in
 *          order. Consecutive ranges, all but the last of a multiple of 8 elements, thus add what
 *          one call over their union adds.
 *   axpys: x[v][j] -= y[FBF__SOLVE_G q + v] * r[q][j] for j in [j0, j1), q from nr - 1 down to 0;
 *          the x[v] must be distinct arrays, none overlapping a row.
 * Each vector gets the same operations in the same order whatever g and its place among them. */
enum { FBF__SOLVE_G = 8 };
int fbf__dense_solve_rows(const fbf__dense_kernels *k);
void fbf__dense_dots(const fbf__dense_kernels *k, const double *const *r, int nr,
                     double *const *x, int j0, int j1, int g, double *acc);
void fbf__dense_axpys(const fbf__dense_kernels *k, const double *const *r, int nr,
                      double *const *x, int j0, int j1, int g, const double *y);

#endif
