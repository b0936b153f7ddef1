/* Dense Cholesky of the stiffness blocks K_d (src/cholesky.c), on the paper's 1-based
 * row-pointer matrices, with the kernels of src/dense_kernels.c. */
#ifndef FBF_CHOLESKY_H
#define FBF_CHOLESKY_H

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
/* y[v] = A x[v] for v < g <= FBF__SOLVE_G (8), A symmetric given by its lower triangle l (the
 * layout of fbf__lower_alloc), vectors 1-based, the y[v] distinct from the x[v] and from l: the
 * products of conjugate gradients (src/krylov.c), with the solves' kernels. */
void fbf__lower_multiply(double *const *l, int n, double *const *x, double *const *y, int g);
/* For the tests: the same with the kernel version `version` of fbf__dense_kernels_pick;
 * FBF_E_UNSUPPORTED when this build or CPU lacks it. */
fbf_status fbf__cholesky_decompose_version(double **a, int n, int version);
fbf_status fbf__cholesky_solve_many_version(double *const *l, int n, double *const *b, int m,
                                            int version);

#endif
