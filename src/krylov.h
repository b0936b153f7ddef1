/* Nonlinear mode between factorizations (src/krylov.c; docs/method.md, "Loading in steps"): the
 * stiffness blocks of the current shape solved by conjugate gradients, preconditioned by the
 * factor in hand instead of factoring every increment. The factor is of an older shape;
 * K_old^-1 K_new is close to the identity while the shape has not moved far, so a few
 * iterations reach the tolerance, each one pass over K_new and one solve pair with the factor. */
#ifndef FBF_KRYLOV_H
#define FBF_KRYLOV_H

#include "solve.h"

/* The relative tolerance of a solve: sqrt(r^T M^-1 r / b^T M^-1 b) <= it (M the factored
 * matrix; the preconditioned residual is the energy norm of the error when M is close to K). */
#define FBF__KRYLOV_TOLERANCE 1e-10

/* The system's matrix becomes K_d of the shape now in s->p (its vector_S computed), stored for
 * products, with the fixed set the factor was made with; the factor stays as preconditioner. */
fbf_status fbf__krylov_assemble(fbf__system *s);
/* y[D k + d] = K_d^-1 y[D k + d] (1-based N-vectors) for k < m, by preconditioned CG to
 * FBF__KRYLOV_TOLERANCE, from guess[D k + d] where guess and it are not NULL (else from 0).
 * FBF_E_DIVERGED with s->krylov_failed = 1 when a vector needs more than
 * s->refactor_iterations iterations or the iteration breaks down (not positive). */
fbf_status fbf__krylov_solve_blocks(fbf__system *s, double *const *y, const double *const *guess,
                                    int m);
void fbf__krylov_free(fbf__system *s);

#endif
