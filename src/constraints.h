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
 * columns once (a solve of three vectors) and its share of C H C^T's Cholesky (m^3 / 6) and of
 * the rows' responses (m (n + 1)) per step. The host's new fixes stay until a factorization
 * takes them in, so they may take FBF__MAX_CONSTRAINTS axes. A grab's axes come and go with
 * the grab (src/body_grab.c) and each grab held as rows saves two factorizations (its grab and
 * its release), so grabs may hold FBF__MAX_GRAB_CONSTRAINTS more (a patch of 128 vertices;
 * measured on liver2, N = 1,170: a frame of a 125-vertex grab 3.4 ms as rows, 5.3 ms with
 * them factored, and 80 ms for each of the two factorizations rows save). W's factor and w
 * are kept while the rows and the factor stay (built_for): a grab's frames do not make them
 * again (before: 25 ms a frame at 125 vertices). */
#define FBF__MAX_CONSTRAINTS 48
#define FBF__MAX_GRAB_CONSTRAINTS (3 * 128)

typedef struct fbf__constraints {
    int m, capacity;   /* constrained unknowns, and the room for them */
    int *unknown;      /* [m] 1-based system index i + d N of each */
    int *vertex, *axis; /* [m] each as a FIX row (src/rows.h): its vertex (1-based) and axis */
    double *dir;       /* [3 m] its direction, the axis */
    double *W;         /* [m m] C H C^T, then its Cholesky factor (lower, row-major) */
    double *rhs;       /* [m] scratch: delta - C u, then lambda */
    double *z, *mu;    /* [m] scratch of the volume direction */
    double *w[3];      /* [1..N] the pressure response with the constraints held (keep_volume) */
    /* The rows W and w were made for (work kept by the factor's generation): a step with the
     * same new fixes on the same factor (a grab's frames) takes them as they are. */
    int built_m, built_generation; /* 0: none */
    long builds;       /* W and w made, summed (for the tests) */
} fbf__constraints;

/* At the start of a step whose planner (src/body_step.c, plan_fixes) found m new fixed axes that
 * rows can hold: they become the constraints, C H C^T built and factored (or kept from the last
 * step when its rows and factor were these). *refactor = 1 when it is not positive definite (or
 * the held pressure response is singular): refactor instead. */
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
