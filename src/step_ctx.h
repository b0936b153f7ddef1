/* What the units of a step read and write of a body: the contact (src/contact.c), the fixes held
 * as rows (src/constraints.c), the reactions (src/reactions.c) and the exact volume
 * (src/volume.c). The body (src/body*.c) fills one at create and refreshes its tool fields before
 * using it (fbf__body_ctx); the units see nothing else of the body and never call back into it,
 * so they sit below the body, beside the system. */
#ifndef FBF_STEP_CTX_H
#define FBF_STEP_CTX_H

#include "columns.h"
#include "common.h"
#include "constraints.h"
#include "contact.h"
#include "fiberfluid/paper.h"
#include "solve.h"
#include "state.h"
#include "tool.h"

#include <stddef.h>

/* The exact volume's cache of the response shape (src/volume.c). */
typedef struct fbf__volume_cache {
    double *wgrad[3];  /* [1..N] dV/dx at x = sys.Z */
    double volume;     /* V(sys.Z) */
    int generation;    /* the sys.generation they are of (0: none) */
    double known;      /* V of the shape now as the volume Newton left it, NaN: not known */
} fbf__volume_cache;

typedef struct fbf__step_ctx {
    int N;
    fbf_mode mode;
    double extent;                  /* the rest shape's bounding-box diagonal */
    fbf_paper *p;                   /* the shape now (p->X/Y/Z), its geometry, fixes, B */
    fbf__system *sys;               /* the factored system */
    fbf__columns *columns;          /* its response columns */
    fbf__constraints *constraints;  /* fixes held as rows on the factor */
    fbf__contact *contact;          /* the tools' rows and the contact's answer */
    fbf__volume_cache *vol;
    fbf__state *now;                /* the body's state */
    const fbf_allocator *allocator;
    fbf__tool *tools;               /* tool_slots slots (refreshed: add_tool may move them) */
    int tool_slots, tools_used;
    const int *pin;                 /* [3] the pinned vertex of each axis only tools hold, 0 */
    double *const *start;           /* [3][1..N] the increment's start shape */
    double *const *rest;            /* [3][1..N] the rest shape */
    double *rhs;                    /* [1..n] the increment's loads (before its bcs) */
    double *predictor;              /* [1..n] scratch, free between the increment's solves */
    double *row;                    /* [1..N] scratch of a stiffness row */
    char *error;                    /* where a failure's message goes */
    size_t error_size;
} fbf__step_ctx;

/* Writes the message (printf-like) into ctx->error and returns st. */
fbf_status fbf__step_fail(fbf__step_ctx *ctx, fbf_status st, const char *format, ...)
    FBF__PRINTF_LIKE;

#endif
