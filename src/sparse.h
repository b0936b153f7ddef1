/* The SuiteSparse factorizations (src/sparse.c): CHOLMOD and KLU behind small wrappers. */
#ifndef FBF_SPARSE_H
#define FBF_SPARSE_H

#include "fiberfluid.h"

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
