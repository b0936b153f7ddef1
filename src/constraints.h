/* New fixes on the factor in hand (src/constraints.c). Linear mode keeps the rest
 * shape's factor of the fixed set it was made with; an axis the host fixed since is a
 * constraint C u = delta on that factor's solution, through the response columns of its vertex
 * (src/columns.c): with H the factor's response (pressure eliminated),
 *     u = H (B + C^T lambda),  (C H C^T) lambda = delta - C H B,
 * lambda the supports' forces on the new fixes. Which fixes become rows is the planner's
 * (src/body_step.c, plan_fixes). */
#ifndef FBF_CONSTRAINTS_H
#define FBF_CONSTRAINTS_H

#include "fiberfluid.h"

struct fbf__step_ctx;

/* New fixed axes held by constraints before a refactorization pays: each costs its vertex's
 * columns once (a solve of three vectors) and m^2 / 2 of the Cholesky of C H C^T per step. */
#define FBF__MAX_CONSTRAINTS 48

typedef struct fbf__constraints {
    int m, capacity;   /* constrained unknowns, and the room for them */
    int *unknown;      /* [m] 1-based system index i + d N of each */
    int *vertex, *axis; /* [m] each as a FIX row (src/rows.h): its vertex (1-based) and axis */
    double *dir;       /* [3 m] its direction, the axis */
    double *W;         /* [m m] C H C^T, then its Cholesky factor (lower, row-major) */
    double *rhs;       /* [m] scratch: delta - C u, then lambda */
    double *z, *mu;    /* [m] scratch of the volume direction */
    double *w[3];      /* [1..N] the pressure response with the constraints held (keep_volume) */
} fbf__constraints;

/* At the start of a step whose planner (src/body_step.c, plan_fixes) found m new fixed axes that
 * rows can hold: they become the constraints, C H C^T built and factored. *refactor = 1 when it
 * is not positive definite (or the held pressure response is singular): refactor instead. */
fbf_status fbf__constraints_hold(struct fbf__step_ctx *ctx, int m, int *refactor);
/* u[1..n] (a solution of the factor, p->B layout) gets the constraint forces that make the new
 * axes move by delta (delta[1..n-1], NULL: not at all). No-op when m = 0. */
fbf_status fbf__constraints_apply(struct fbf__step_ctx *ctx, double *u, const double *delta);
/* B[1..n] (the increment's loads) loses the loads on the constrained axes: their supports take
 * them, as a factored fix's do (the reactions read the loads from the increment's rhs), and the
 * constraint forces would cancel their response only to rounding. */
void fbf__constraints_drop_loads(struct fbf__step_ctx *ctx, double *B);
/* The pressure response keep_volume follows: sys.Z, or w with the constraints held. */
double **fbf__constraints_direction(struct fbf__step_ctx *ctx);
void fbf__constraints_free(fbf__constraints *c, const fbf_allocator *a);

#endif
