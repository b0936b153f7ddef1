/* The body: the host API's state around one fbf_paper (private). */
#ifndef FBF_BODY_H
#define FBF_BODY_H

#include "columns.h"
#include "model.h"
#include "common.h"
#include "constraints.h"
#include "contact.h"
#include "frame.h"
#include "fiberfluid/paper.h"
#include "solve.h"
#include "state.h"
#include "step_ctx.h"
#include "tool.h"

/* fbf_body_def.max_increments by default: that many increments take seconds on a small mesh and
 * minutes on an organ mesh; a larger request is more likely a host's bug, and INT_MAX of them
 * would run for hours with no way to stop them (the timings: CHANGELOG.md). */
#define FBF__DEFAULT_MAX_INCREMENTS 1000000

/* p.Fixed of a vertex pinned in the factor of an axis that only tools hold (the host's fixes
 * are 1): the factor treats it as fixed, the contact as free (src/contact.c). */
#define FBF__PIN 2

/* fbf_body.force_pending besides a vertex: no applied force differs from its target; not known
 * (any may: the lean step then takes the ordinary path once, which settles them). */
enum { FBF__FORCES_SETTLED = -1, FBF__FORCES_ANY = -2 };

/* Work of a grab slot (src/body_grab.c), not state: linear mode's sum over the grab's vertices
 * of the rows of each K_d of the factored matrix, its force's O(N) part (fbf__reactions_sum). */
typedef struct fbf__grab_rows {
    double *sum[3];         /* [1..N] per axis, NULL for a free slot */
    int generation;         /* the sys.generation they are of (0: none) */
    double force[3];        /* fbf_body_get_grab_force's answer ... */
    unsigned force_of;      /* ... for readouts.version + 1 (0: none) */
} fbf__grab_rows;

/* The read-outs computed on first read after a change of the state (fiberfluid.h: the first
 * read fills them): each is valid while its stamp is version + 1. Every call that may change the
 * state (FBF__BEGIN_CHANGE) moves version on. */
typedef struct fbf__readouts {
    unsigned version;
    double *reactions;      /* 0-based 3N: fbf_body_get_reactions's answer (linear mode) */
    unsigned reactions_of;
} fbf__readouts;

struct fbf_body {
    fbf_allocator allocator;
    fbf__state now;         /* what a step may change (src/state.h); the read-outs see it */
    fbf__state saved;       /* the snapshot of `now` a step takes at its start (its rollback) */
    fbf__model *model;      /* what never changes after create, shared with copies */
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
    int (*progress)(int done, int total, void *user); /* the def's, NULL: none */
    void *progress_user;
    double *rest[3];        /* the model's rest positions [1..N] per axis (also the strain law's
                               X0), read-only: swap_rest moves these pointers, never the data */
    double *delta;          /* [1..n] prescribed-displacement increment per unknown */
    /* One increment (src/body_step.c): where it started, to take it again or roll it back. */
    double *start[3];       /* positions [1..N] per axis at the start of the increment */
    double *start_normals[3]; /* face area vectors [1..NFaces] at the start of the increment */
    signed char *next_winding; /* 3 F: now.winding after the increment (step_checks.h) */
    double *predictor;      /* [1..n] the predictor's solution */
    /* Concave culling (src/cull.c): the kept-fiber bitset (p.Kept points to it). */
    unsigned char *kept;    /* re-culling: the kept fibers of the shape now (the state's; the
                               rest shape's are the model's) */
    int recull;             /* nonlinear mode: cull again every increment */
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
    /* Rigid tools (src/tool.c, src/contact.c). */
    fbf__tool *tools;       /* tool_slots slots (removed ones unused), allocated tool_capacity */
    int tool_slots, tool_capacity, tools_used;
    int pin[3];             /* per axis: the pinned vertex (1-based) of an axis no fix holds, 0 */
    fbf__contact contact;   /* the contact solve's scratch and its last answer */
    fbf__columns columns;   /* the factor's response columns (tools, drag frames, fixes) */
    fbf__grab_rows *grab_rows; /* [now.grab_capacity] per grab slot (src/body_grab.c) */
    int *loaded;            /* [N] scratch: the loaded vertices of a drag frame (body_step.c) */
    int frame_vertex;       /* the increment's solve is a lean frame of this vertex, 0: not */
    int force_pending;      /* the only vertex (0-based) whose applied force may differ from its
                               target (every other one's equal to it bit for bit), or
                               FBF__FORCES_SETTLED / FBF__FORCES_ANY (body_step.c, lean steps) */
    fbf__volume_cache vol;  /* the exact volume's (src/volume.c) */
    fbf__constraints constraints; /* linear mode: fixes newer than the factor */
    double *rhs;            /* [1..n] the loads of the increment's last solve (before its bcs) */
    double *row;            /* [1..N] scratch of a stiffness row */
    fbf__step_ctx ctx;      /* the step's units' view of this body (fbf__body_ctx) */
    fbf__frame frame;       /* lean drag frames (src/frame.h, src/body_frame.c) */
    fbf__readouts readouts; /* cached read-outs (fbf__readouts) */
    int busy;               /* a call that runs the host's callbacks (progress, support
                               functions, the strain law) is under way: calls on the body from
                               them are refused (FBF__REFUSE_IF_BUSY) */
    char error[FBF_ERROR_SIZE];
};

/* The view of b for the units of a step (src/step_ctx.h), its tool fields made current. */
static inline fbf__step_ctx *fbf__body_ctx(fbf_body *b)
{
    b->ctx.tools = b->tools;
    b->ctx.tool_slots = b->tool_slots;
    b->ctx.tools_used = b->tools_used;
    return &b->ctx;
}

/* A new body of def (known and validated: fbf_body_create_ex) or, when shared is not NULL, of
 * that model (a copy: def is the original's as it is now, its positions and triangles unread). */
fbf_status fbf__body_new(const fbf_body_def *def, fbf__model *shared, fbf_body **out,
                         char *error, size_t error_size);
/* The host's def as this library knows it (defaults for the fields an older header lacks; a
 * newer one refused): fbf_body_create_ex's first step. */
fbf_status fbf__body_def_known(const fbf_body_def *host_def, fbf_body_def *known, char *error,
                               size_t error_size);
/* Validates a known def (its mesh included) and makes the body: fbf_body_create_ex's rest. */
fbf_status fbf__body_create_known(const fbf_body_def *def, fbf_body **out, char *error,
                                  size_t error_size);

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

/* FBF_E_INVALID_ARGUMENT, with a message naming `call`: the body is busy in a call that runs one of
 * its callbacks, and a call from there would change it under that call (free what it uses, nest
 * a step in a step). */
fbf_status fbf__body_refuse_busy(fbf_body *b, const char *call);
#define FBF__REFUSE_IF_BUSY(b, call)                                                             \
    do {                                                                                         \
        if ((b)->busy) return fbf__body_refuse_busy((b), (call));                                \
    } while (0)
/* The start of a call that may change the state: refused while busy, and the cached read-outs
 * (fbf__readouts) are of the state before it. */
#define FBF__BEGIN_CHANGE(b, call)                                                               \
    do {                                                                                         \
        FBF__REFUSE_IF_BUSY(b, call);                                                            \
        (b)->readouts.version++;                                                                 \
    } while (0)

/* Records the message (printf-like) of a failed call in b->error and returns st. */
fbf_status fbf__body_fail(fbf_body *b, fbf_status st, const char *format, ...) FBF__PRINTF_LIKE;

/* fbf_body_fix of vertices[0..count-1] (0-based) with axes, checked whole first (batch: the
 * messages name the entry): refuses a vertex a grab holds unless by_grab (src/body_setters.c). */
fbf_status fbf__body_fix_vertices(fbf_body *b, int count, const int *vertices, unsigned axes,
                                  int batch, int by_grab);
/* FBF_E_INVALID_ARGUMENT with a message when a grab holds vertex v (entry >= 0: of a batch),
 * for the calls that would change its fix or prescription (call); else FBF_OK. */
fbf_status fbf__body_refuse_grabbed(fbf_body *b, int v, int entry, const char *call);
/* Grabs (src/body_grab.c): the work of a copy's grabs (to has from's state layout; its state's
 * grab arrays are made for fbf__state_copy to fill), and freeing. */
fbf_status fbf__body_copy_grabs(fbf_body *to, const fbf_body *from);
void fbf__body_free_grabs(fbf_body *b);

/* Tools (src/body_tools.c): freeing, committing an increment's contact, posing for one. */
void fbf__body_free_tools(fbf_body *b);
void fbf__body_commit_contact(fbf_body *b);
void fbf__body_pose_tools(fbf_body *b, double f);

/* Geometry routines of the paper on the shape now in p.X/Y/Z. */
fbf_status fbf__body_geometry(fbf_body *b);
/* The same when a drag frame left p's geometry behind the shape (src/body_frame.c): whoever
 * reads p's S_i, A_k or their totals outside a step calls it first. */
fbf_status fbf__body_fresh_geometry(fbf_body *b);

/* Lean drag frames (src/body_frame.c, src/frame.h). Whether the body's increments may be frames
 * (linear mode on the rest loads, exact volume, no tools, no fix held as a row). */
int fbf__frame_possible(const fbf_body *b);
/* The frame of loads f[3] on `vertex` (1-based) and volume change dV toward the volume goal:
 * p's positions and the pressure; *far the vertex that moved furthest from b->start, *moved by
 * how much. p's geometry is left stale. */
fbf_status fbf__frame_take(fbf_body *b, int vertex, const double f[3], double dV, double goal,
                           int *far, double *moved);
/* The frame's fold check (fbf__first_inverted_face's answer): on the faces that can have
 * turned, or on all (*full) when too many can; -1 when the geometry of the shape fails. */
int fbf__frame_first_inverted(fbf_body *b, int *full);
/* The windings of the frame's check into the state (full: next_winding, all of them). */
void fbf__frame_commit_windings(fbf_body *b, int full);
/* The frames' references are no longer of the shape (a step that was no frame, a reset). */
void fbf__frame_forget(fbf_body *b);
/* A copy of a body takes the reference, so that its frames compute as the original's. */
fbf_status fbf__frame_copy(fbf_body *to, const fbf_body *from);
void fbf__frame_free(fbf_body *b);

#endif
