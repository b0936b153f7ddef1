/* Private solver kernels behind the body's solvers (FBF_SOLVER_*). */
#ifndef FBF_SOLVER_H
#define FBF_SOLVER_H

#include "fiberfluid.h"

/* Dense Cholesky of a symmetric positive definite a[1..n][1..n] (the 1-based layout of
 * fbf_matrix_alloc: rows a[1..n], column 0 unused), in place: on return the lower triangle
 * (j <= i) holds L with A = L L^T; the strict upper triangle is not referenced. Blocked for
 * cache. FBF_E_SINGULAR when a pivot is <= 0 or <= n eps max|a_jj| (not positive definite, e.g.
 * no fixed vertex in that direction), FBF_E_NOT_FINITE for NaN/Inf, FBF_E_INVALID_ARGUMENT for
 * NULL rows or n < 1. Allocates nothing. */
fbf_status fbf__cholesky_decompose(double **a, int n);
/* Solves A x = b in place (b[1..n] becomes x) with the factor of fbf__cholesky_decompose. */
fbf_status fbf__cholesky_solve(double *const *l, int n, double *b);
/* Solves for m right-hand sides at once: b is m blocks b[k][1..n], k = 0..m-1. */
fbf_status fbf__cholesky_solve_many(double *const *l, int n, double *const *b, int m);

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

#endif
