/* The factored system behind a body or fbf_paper_solve (src/solve.c). */
#ifndef FBF_SYSTEM_H
#define FBF_SYSTEM_H

#include "fiberfluid/paper.h"

#include <stddef.h>

struct fbf__sparse_chol;
struct fbf__sparse_lu;

typedef struct fbf__system {
    fbf_paper *p;           /* the paper's arrays: geometry, constants, Fixed, A */
    fbf_allocator allocator;
    fbf_timings *timings;   /* where the last factorization adds its seconds */
    fbf_solver kind;        /* resolved: never FBF_SOLVER_AUTO */
    fbf_bc bc;
    int distinct;           /* BLOCK/SPARSE: 1 when K_x = K_y (= K_z), else Dim */
    double **K[3];          /* BLOCK: Cholesky factors, lower triangles (fbf__lower_alloc) */
    struct fbf__sparse_chol *chol[3]; /* SPARSE */
    struct fbf__sparse_lu *klu;       /* SPARSE_LU */
    int *colptr, *rowind;   /* CSC scratch for the sparse solvers */
    double *values;
    size_t capacity;        /* entries the CSC scratch holds */
    double *S[3];           /* [1..N] the matrix's S_d (0 where ELIMINATE removes the unknown) */
    double *Z[3];           /* [1..N] K_d^-1 S_d */
    double SZ;              /* sum_d S_d . Z_d */
    double *row;            /* [1..N] scratch row */
    double *snap[7];        /* the matrix's geometry: X, Y, Z, |S|, S_x, S_y, S_z [1..N] */
    double *work[3];        /* [1..N] BLOCK solves, work[d] + 1 64-byte aligned (see solve.c) */
    double *work_block;     /* the allocation behind work */
} fbf__system;

/* Resolves AUTO, checks the choice (FBF_E_UNSUPPORTED without SuiteSparse), binds p. */
fbf_status fbf__system_choose(fbf__system *s, fbf_paper *p, const fbf_allocator *a,
                              fbf_solver asked, fbf_bc bc, char *err, size_t size);
/* Factors the system of the shape now in p (its vector_S computed); adds to *timings. */
fbf_status fbf__system_factor(fbf__system *s, fbf_timings *timings);
/* Solves B[1..n] in place (B becomes u, B[n] the pressure). delta[1..n-1]: increments of the
 * prescribed displacement of fixed unknowns (NULL: none), added to B under the penalty and
 * imposed exactly under ELIMINATE. */
fbf_status fbf__system_solve(fbf__system *s, double *B, const double *delta);
void fbf__system_free(fbf__system *s);

#endif
