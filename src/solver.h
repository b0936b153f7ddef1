/* Private solver kernels behind the body's solvers (FBF_SOLVER_*). */
#ifndef FBF_SOLVER_H
#define FBF_SOLVER_H

#include "fiberfluid.h"

/* Dense Cholesky of a symmetric positive definite a[1..n][1..n] (the 1-based layout of
 * fbf_matrix_alloc: rows a[1..n], column 0 unused; or only the lower triangle, from
 * fbf__lower_alloc), in place: on return the lower triangle (j <= i) holds L with A = L L^T;
 * the strict upper triangle is not referenced. Blocked for cache. FBF_E_SINGULAR when a pivot
 * is <= 0 or <= n eps a_jj of its own row (not positive definite, e.g. no fixed vertex in that
 * direction), FBF_E_NOT_FINITE for NaN/Inf, FBF_E_INVALID_ARGUMENT for
 * NULL rows or n < 1. Allocates nothing. */
fbf_status fbf__cholesky_decompose(double **a, int n);
/* A matrix for fbf__cholesky_decompose with the lower triangle only: rows a[1..n], row i holding
 * columns 1..i (and padding to a multiple of 8), rows back to back, column 1 of every row 64-byte
 * aligned. a[0] is the start of the block, not a row, and a[i][0] is not storage of row i (it is
 * the last padding cell, or the diagonal, of row i - 1). NULL when n < 1 or out of memory. Free
 * with fbf_matrix_free. */
double **fbf__lower_alloc(int n, const fbf_allocator *allocator);
/* Solves A x = b in place (b[1..n] becomes x) with the factor of fbf__cholesky_decompose. */
fbf_status fbf__cholesky_solve(double *const *l, int n, double *b);
/* Solves for m right-hand sides at once: b is m blocks b[k][1..n], k = 0..m-1. */
fbf_status fbf__cholesky_solve_many(double *const *l, int n, double *const *b, int m);
/* The solves read only the lower triangle of l. They refuse NULL pointers, n < 1 or m < 1
 * (FBF_E_INVALID_ARGUMENT), a diagonal entry of L that is not finite and > 0 (FBF_E_SINGULAR)
 * and a non-finite b (FBF_E_NOT_FINITE), leaving b as it was; FBF_E_NOT_FINITE also when the
 * solution overflows. The b[k] must be distinct arrays, none a row of l. Each b[k] gets the same
 * operations in the same order as from fbf__cholesky_solve: the results agree bit for bit. */
/* fbf__cholesky_solve_many without the scans of its arguments, for the hot loop of a linear-mode
 * step: l must be a factor that fbf__cholesky_decompose returned FBF_OK for, the b[k] finite,
 * distinct and n, m >= 1. Still FBF_E_NOT_FINITE when a solution overflows. */
fbf_status fbf__cholesky_solve_factored(double *const *l, int n, double *const *b, int m);
/* For the tests: the same with the kernel version `version` of fbf__dense_kernels_pick;
 * FBF_E_UNSUPPORTED when this build or CPU lacks it. */
fbf_status fbf__cholesky_decompose_version(double **a, int n, int version);
fbf_status fbf__cholesky_solve_many_version(double *const *l, int n, double *const *b, int m,
                                            int version);

/* The kernels of the dense factorizations, in src/lu.c, shared with src/cholesky.c. One version
 * per instruction set: 0 automatic, 1 baseline C, 2 AVX2+FMA, 3 AVX-512; NULL when this build or
 * CPU lacks it. */
typedef struct fbf__dense_kernels fbf__dense_kernels;
const fbf__dense_kernels *fbf__dense_kernels_pick(int version);
/* A22 -= L21 L21^T on the lower triangle, in place on the rows a[..] (1-based as above):
 *     a[i][j] -= sum_{k0 <= k < k1} a[i][k] * a[j][k]   for i in [i0, i1), j in [j0, j1), j <= i,
 * where [k0, k1) lies left of [j0, j1). Reads and writes nothing above the diagonal. */
void fbf__dense_update_lower(const fbf__dense_kernels *k, double *const *a, int i0, int i1,
                             int j0, int j1, int k0, int k1);
/* max |a[i][j]| over the lower triangle (1 <= j <= i <= n) into *amax, or FBF_E_NOT_FINITE for a
 * NaN or an infinity there. */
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

/* Sparse factorizations through SuiteSparse (src/sparse.c). Matrices are given in compressed
 * column form, 0-based: colptr[0..n], rowind[0..nnz-1], values[0..nnz-1], row indices sorted
 * within each column. SuiteSparse keeps its own process-wide allocator; each object has its own
 * Common, so distinct objects may be used from distinct threads. Built with SUITESPARSE=0,
 * every create returns FBF_E_UNSUPPORTED. */
typedef struct fbf__sparse_chol fbf__sparse_chol; /* CHOLMOD, symmetric positive definite */
typedef struct fbf__sparse_lu fbf__sparse_lu;     /* KLU, general square */

/* The allocator serves the wrapper object itself. */
fbf_status fbf__sparse_chol_create(const fbf_allocator *a, fbf__sparse_chol **out);
/* Factors the matrix whose UPPER triangle (row <= column) is given. The symbolic analysis of the
 * first call is kept and reused while n and the pattern stay the same (nonlinear mode refactors
 * with new values only); a new pattern is analysed anew. FBF_E_SINGULAR when not positive
 * definite. */
fbf_status fbf__sparse_chol_factor(fbf__sparse_chol *s, int n, const int *colptr,
                                   const int *rowind, const double *values);
/* b[0..n-1] becomes the solution of A x = b. */
fbf_status fbf__sparse_chol_solve(fbf__sparse_chol *s, double *b);
void fbf__sparse_chol_destroy(fbf__sparse_chol *s);

fbf_status fbf__sparse_lu_create(const fbf_allocator *a, fbf__sparse_lu **out);
/* Factors the full matrix (all entries given); the analysis is kept while the pattern stays the
 * same (klu_refactor), otherwise redone. FBF_E_SINGULAR when KLU finds it singular. */
fbf_status fbf__sparse_lu_factor(fbf__sparse_lu *s, int n, const int *colptr, const int *rowind,
                                 const double *values);
fbf_status fbf__sparse_lu_solve(fbf__sparse_lu *s, double *b);
void fbf__sparse_lu_destroy(fbf__sparse_lu *s);
/* A factor call refused for its input (FBF_E_INVALID_ARGUMENT, FBF_E_NOT_FINITE) changes nothing;
 * after any other failure the solves return FBF_E_INVALID_ARGUMENT until a factor call succeeds.
 * For the tests: successful cholmod_analyze / klu_analyze calls and full klu_factor calls (the
 * other factor calls were klu_refactor) of an object; 0 for NULL and without SuiteSparse. */
int fbf__sparse_chol_analyses(const fbf__sparse_chol *s);
int fbf__sparse_lu_analyses(const fbf__sparse_lu *s);
int fbf__sparse_lu_full_factors(const fbf__sparse_lu *s);

#endif
