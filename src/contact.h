/* Unilateral contact (frictionless or sticking) of the body with its rigid tools (src/contact.c):
 * per solve of an increment, the linear complementarity problem on the contact compliance
 * W = C H C^T over the factor in use, by a primal-dual active set (projected Gauss-Seidel when
 * W_AA is not positive definite). H is the response of the paper's system to a load with the
 * pressure eliminated, so every solver serves: three solves of A per contact vertex (its x, y, z
 * columns, kept per factorization by src/columns.c; linear mode keeps them for the body's life,
 * so a tool that keeps pressing costs only its new vertices) give W's columns. */
#ifndef FBF_CONTACT_H
#define FBF_CONTACT_H

#include "fiberfluid.h"

#include <stddef.h>

struct fbf__step_ctx;

typedef struct fbf__contact {
    int k, capacity;       /* candidates, and the room for them */
    int *vertex;           /* [k] 1-based vertex of candidate c */
    int *tool;             /* [k] its tool's slot */
    int *active;           /* [k] the row is in the active set */
    int *kind;             /* [k] FBF__ROW_PUSH: the normal (a push, >= 0); FBF__ROW_STICK: a
                              tangent of a vertex stuck to a sticking tool (a grip, either sign;
                              src/rows.h) */
    int *owner;            /* [k] the vertex's normal row */
    int matrix_capacity;   /* rows W, block and factor hold */
    int floating;          /* axes held by the tools alone (pinned: ctx->pin) */
    int axis[3];           /* those axes */
    double net[3];         /* the increment's net free load along each */
    int pushed[3];         /* that load is more than rounding */
    double alpha[3];       /* the rigid translation along each (an unknown of the contact) */
    double beta[3];        /* the same for the volume Newton's direction */
    double *gy;            /* [3 capacity] scratch of the Schur complement */
    int *wdone;            /* [k] column c of W is filled (src/contact.c, fill_column) */
    int *frows, factor_m;  /* the active rows whose W block c->factor holds (0: none) */
    int *prev_vertex, prev_k, prev_generation; /* the rows of the last solve (same_rows) */
    double *prev_normal;
    int unheld;            /* the active set found no rows that hold the floating axes */
    int vectors_ready;     /* u0, load, pending, vforce, forced, pins and w are allocated */
    int unreleased;        /* linear mode: u0 still holds the old forces' response H F_old
                              (the free solution is u0 - H F_old; released in the pass that
                              applies the new ones, src/contact.c apply_forces) */
    int *forced, nforced;  /* [N] the vertices (1-based) with old forces (ctx->now) */
    double *hf;            /* [1..3N] as u: H F_old at the entries whose hf_stamp is hf_clock
                              (the gaps', src/contact.c old_response_at_rows) */
    int *hf_stamp, hf_clock; /* [1..3N] */
    double *hf_force;      /* 0-based 3N: the F_old and hf_generation hf is of */
    int hf_generation;
    int *pins;             /* [4N] scratch: the vertices whose columns the contact pins */
    int volume_next;       /* the body wants this solve's volume direction (the increment's
                              last solve, exact volume): computed in the forces' pass */
    int volume_ready;      /* mu, zmu and load = H (sum mu n) are of the last pass's rows */
    double *vforce;        /* 0-based 3N: sum mu_c n_c per vertex (the volume's pass) */
    int nomem;             /* an allocation inside the active set failed */
    const fbf_allocator *allocator; /* the body's, for the saddle system's scratch */
    double *normal;        /* [3k] the tool's outward normal at the linearisation point */
    double *q;             /* [k] the gap at lambda = 0 */
    double *lambda;        /* [k] the normal force (>= 0) */
    double *W;             /* [k k] n_c . (H n_d e_d) at vertex c */
    double *block;         /* [k k] scratch: the active block of W */
    double *factor;        /* [k k] scratch of the active block's Cholesky */
    int *index;            /* [k] scratch: the active candidates */
    double *rhs;           /* [k] scratch */
    double *z;             /* [k] n_c . Z at vertex c (the volume Newton's) */
    double *mu;            /* [k] the volume Newton's contact response to a unit pressure */
    double *u0;            /* [n + 1] the increment's solution without new contact forces
                              (with the old ones while unreleased) */
    double *load;          /* [n + 1] a load vector, solved in place */

    double *pending;       /* 0-based 3N: the contact forces at the end of the increment */
    double *w[3];          /* [1..N] the volume Newton's direction with contacts held */
    int iterations;        /* active-set iterations of the last solve */
    double zmu;            /* z . mu of the volume direction */
    double pressure_moved; /* the volume Newton's steps along Z since the last contact solve */
} fbf__contact;

/* p->B holds the increment's solution u (from the increment's start, ctx->start). Replaces it by
 * the solution with the tools' contact forces: no vertex inside a tool at its end-of-increment
 * pose, every force a push. The forces go to c->pending (committed with the increment). */
fbf_status fbf__contact_solve(struct fbf__step_ctx *ctx);

/* After the volume Newton moved the shape (p->B: the shape and pressure now, from the
 * increment's start): the part of its move that a pressure change makes (along Z) joins the
 * increment's free solution, its contact forces become unknowns again, and the contact is
 * solved anew from p->B (a vertex the Newton pushed into a tool). */
fbf_status fbf__contact_resolve(struct fbf__step_ctx *ctx);
/* The deepest a vertex of the current shape that a tool may push (src/contact.c, "Candidates")
 * is inside a tool (0 for none). */
fbf_status fbf__contact_penetration(struct fbf__step_ctx *ctx, double *depth);
/* The vertices of the current shape inside a tool by more than 1e-9 of the extent that no tool
 * may push (fixed in all axes, or the tool tangent to their free axes: their supports hold
 * them), *count, and the deepest, *depth (0 for none). */
fbf_status fbf__contact_blocked(struct fbf__step_ctx *ctx, int *count, double *depth);

/* The volume Newton's direction with the active contacts held (their normal motion zero):
 * w = Z (1 + z . mu / SZ) + H (sum mu_c n_c e_c), z_c = n_c . Z at vertex c, with
 * (W + z z^T / SZ) mu = -z on the pushing contacts; *w points to it (to sys.Z when none
 * pushes). c->mu: the contact force per unit pressure. */
fbf_status fbf__contact_volume_direction(struct fbf__step_ctx *ctx, double ***w);

/* The contact forces move with the volume Newton's step: pending += step mu_c n_c. */
void fbf__contact_volume_step(struct fbf__step_ctx *ctx, double step);

/* Whether a tool with outward normal n at vertex v (1-based) can push it: some free axis of v
 * has a part along n (else its support holds it: "blocked", src/contact.c). */
int fbf__contact_pushable(const struct fbf__step_ctx *ctx, int v, const double n[3]);

/* After a failed step: what the contact solves kept (rows, factor, H F_old) is
 * forgotten, so that the next step computes as a body that never tried it. */
void fbf__contact_forget(fbf__contact *c);

void fbf__contact_free(fbf__contact *c, const fbf_allocator *a);

#endif
