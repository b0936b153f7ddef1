/* The body: the host API's state around one fbf_paper (private). */
#ifndef FBF_BODY_H
#define FBF_BODY_H

#include "columns.h"
#include "common.h"
#include "constraints.h"
#include "contact.h"
#include "fiberfluid/paper.h"
#include "solve.h"
#include "state.h"
#include "tool.h"

/* fbf_body_def.max_increments by default: that many increments take about 3 s on a 42-vertex
 * sphere and minutes on an organ mesh; a larger request is more likely a host's bug (INT_MAX
 * increments took two hours on the 42-vertex sphere, with no way to stop them). */
#define FBF__DEFAULT_MAX_INCREMENTS 1000000

/* p.Fixed of a vertex pinned in the factor of an axis that only tools hold (the host's fixes
 * are 1): the factor treats it as fixed, the contact as free (src/contact.c). */
#define FBF__PIN 2

struct fbf_body {
    fbf_allocator allocator;
    fbf__state now;         /* what a step may change (src/state.h); the read-outs see it */
    fbf__state saved;       /* the snapshot of `now` a step takes at its start (its rollback) */
    fbf_body_def def;       /* as created (positions and triangles NULL): fbf_body_clone */
    fbf_paper p;            /* current shape in p.X/Y/Z; p's geometry is always of that shape */
    int N;                  /* vertices */
    fbf_mode mode;
    int max_increments;     /* the def's: fbf_body_step refuses more */
    fbf_volume volume;      /* the def's volume scheme */
    fbf_stepping stepping;  /* the def's stepping scheme */
    double tolerance;       /* the def's: > 0 adaptive increments */
    int refactor_iterations; /* the def's: nonlinear mode's CG bound (0: refactor always) */
    double max_move;        /* the def's max_increment_displacement times extent */
    double extent;          /* the rest shape's bounding-box diagonal */
    double rest_volume;     /* V of the rest shape */
    int (*progress)(int done, int total, void *user); /* the def's, NULL: none */
    void *progress_user;
    double *rest[3];        /* rest positions, 1-based [1..N] per axis (also the strain law's X0) */
    double *delta;          /* [1..n] prescribed-displacement increment per unknown */
    /* One increment (src/body_step.c): where it started, to take it again or roll it back. */
    double *start[3];       /* positions [1..N] per axis at the start of the increment */
    double *start_normals[3]; /* face area vectors [1..NFaces] at the start of the increment */
    double *unit_normals[3]; /* [1..NFaces] scratch of the fold check */
    double *predictor;      /* [1..n] the predictor's solution */
    int *face_neighbours;   /* 3 per face (0-based): the face across each edge (step_checks.h) */
    /* Concave culling (src/cull.c): the kept-fiber bitset (p.Kept points to it). */
    unsigned char *kept;    /* the live state's kept (now.kept points to it) */
    int recull;             /* nonlinear mode: cull again every increment */
    int *triangles;         /* 0-based copy of the triangles, for re-culling */
    double *xyz;            /* 0-based scratch of the current positions, for re-culling */
    int factored;           /* sys holds factors of the current fixed set: linear mode the rest
                               shape's, nonlinear mode a preconditioner (src/body_step.c) */
    fbf__system sys;
    /* A step or refactor that factors holds the factor it started with until it ends (src/
     * body_step.c): put back if it fails, dropped if it succeeds. */
    fbf__system held;
    int holding;            /* held holds it (a factorization happened since the start) */
    int in_transaction;     /* a step or refactor is under way: its first factorization holds */
    int factored_at_start;
    fbf_timings timings;
    fbf_step_stats stats;   /* of the last step */
    /* Rigid tools (src/tool.c, src/contact.c). */
    fbf__tool *tools;       /* tool_slots slots (removed ones unused), allocated tool_capacity */
    int tool_slots, tool_capacity, tools_used;
    int pin[3];             /* per axis: the pinned vertex (1-based) of an axis no fix holds, 0 */
    fbf__contact contact;   /* the contact solve's scratch and its last answer */
    fbf__columns columns;   /* the factor's response columns (tools, drag frames, fixes) */
    int *loaded;            /* [N] scratch: the loaded vertices of a drag frame (body_step.c) */
    double *wgrad[3];       /* [1..N] dV/dx at x = sys.Z, and V(sys.Z): src/volume.c */
    double wvolume;
    double known_volume;    /* V of the shape now as keep_volume left it, NaN: not known */
    int wgrad_generation;   /* sys.generation they are of (0: none) */
    fbf__constraints constraints; /* linear mode: fixes newer than the factor */
    double *rhs;            /* [1..n] the loads of the increment's last solve (before its bcs) */
    double *row;            /* [1..N] scratch of a stiffness row */
    char error[FBF_ERROR_SIZE];
};

/* Culls the fibers of the shape now in p.X/Y/Z into b->kept, and recounts the connections; on
 * failure err says what failed (a vertex left without fibers). */
fbf_status fbf__body_cull(fbf_body *b, char *err, size_t size);

/* Vertex v (0-based) is one of the body's. */
static inline int fbf__body_vertex_ok(const fbf_body *b, int v) { return v >= 0 && v < b->N; }

/* The first component of v that is not finite, or -1. */
static inline int fbf__non_finite_component(const double v[3])
{
    int k;
    for (k = 0; k < 3; k++)
        if (!fbf__is_finite(v[k])) return k;
    return -1;
}

/* Records the message (printf-like) of a failed call in b->error and returns st. */
fbf_status fbf__body_fail(fbf_body *b, fbf_status st, const char *format, ...) FBF__PRINTF_LIKE;

/* Tools (src/body_tools.c): freeing, committing an increment's contact, posing for one. */
void fbf__body_free_tools(fbf_body *b);
void fbf__body_commit_contact(fbf_body *b);
void fbf__body_pose_tools(fbf_body *b, double f);

/* The increment's reactions (src/reactions.c): adds to b->reaction, at every fixed axis, the
 * loads minus the elastic and pressure forces of the increment's displacement: B + dF_c -
 * (K du - dP S), K and S of the factored matrix (what the support takes). du: p->B layout. */
fbf_status fbf__body_add_reactions(fbf_body *b, const double *du, double dP);
/* Linear mode: the reactions now into out (3N); and, before the fixed set changes, folds them. */
fbf_status fbf__body_linear_reactions(fbf_body *b, double *out);
fbf_status fbf__body_fold_reactions(fbf_body *b);
/* Before fbf_body_fix(vertices[k], axes) for k < count changes which axes are fixed: each
 * changing axis's reaction restarts (a new fix from 0 now, a freed axis keeping what it carries
 * now), one stiffness row per changing axis; the other fixed axes go on as they were. A failure
 * changes nothing. */
fbf_status fbf__body_restart_reactions(fbf_body *b, int count, const int *vertices,
                                       unsigned axes);

/* Geometry routines of the paper on the shape now in p.X/Y/Z. */
fbf_status fbf__body_geometry(fbf_body *b);

#endif
