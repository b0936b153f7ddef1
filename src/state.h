/* What a step may change (src/state.c): the body's state as one table of fields.
 *
 * A body holds two states: `now`, the state the read-outs see, and `saved`, the snapshot a step
 * takes at its start and puts back when it fails. Saving, restoring, copying into a clone,
 * hashing and resetting all walk the same table (state.c, `fields`), so a field added to the
 * struct below and to the table is saved, restored, copied and hashed everywhere at once.
 *
 * Each load is a ramp {target, applied}: the host sets the target, a step moves the applied
 * value to it over its increments.
 *
 * Three of the live state's arrays belong to others and are only pointed to (BORROWED in the
 * table): the shape is the paper's p.X/Y/Z (the paper's routines read it there), the conjugate
 * gradients' guesses are the system's (src/solve.h; bound only while a step saves or restores),
 * the re-culled fibers are the body's. A snapshot owns copies of everything. */
#ifndef FBF_STATE_H
#define FBF_STATE_H

#include "fiberfluid.h"

#include <stddef.h>
#include <stdint.h>

typedef struct fbf__ramp {       /* a load on every vertex: 0-based, 3 per vertex */
    double *target, *applied;
} fbf__ramp;

typedef struct fbf__ramp3 {      /* a vector load */
    double target[3], applied[3];
} fbf__ramp3;

typedef struct fbf__ramp1 {      /* a scalar load */
    double target, applied;
} fbf__ramp1;

typedef struct fbf__tool_state { /* one tool slot: where the last step left it */
    double pos[3], rot[4];       /* the pose the last step reached */
    fbf_tool_contact contact;    /* what it did in the last step */
    double torque[3];            /* the body's torque on it about pos (fbf_body_get_tool_force) */
} fbf__tool_state;

typedef struct fbf__grab {       /* one grab slot (src/body_grab.c); no padding: it is hashed */
    double point[3], radius;     /* as given to fbf_body_grab */
    int first;                   /* its lowest vertex (0-based), -1: a free slot */
    int count;                   /* the vertices it holds, 0: a free slot */
} fbf__grab;

/* The conjugate gradients' starting guesses of nonlinear mode (solve.h: last_y, last_z, Z and
 * what goes with them): a step's solves write them, the next step starts from them. */
enum { FBF__GUESSES = 9 };

typedef struct fbf__state {
    /* The layout, fixed at create. */
    int N;
    int nonlinear;               /* the guesses are saved (nonlinear mode's CG reads them) */
    int recull;                  /* the kept fibers are saved (nonlinear mode's re-culling) */
    int owns_all;                /* 1: a snapshot, every array its own; 0: the live state */
    int F;                       /* triangles */
    /* Shape and pressure. */
    double *shape[3];            /* [1..N] per axis (live: the paper's p.X, p.Y, p.Z) */
    double pressure;             /* accumulated P */
    /* Loads. */
    fbf__ramp force;             /* forces */
    int forces_set;              /* a force target was ever nonzero (else both stay 0) */
    fbf__ramp shift;             /* prescribed displacements of fixed axes */
    int shifts_set;              /* a prescribed displacement was ever nonzero */
    fbf__ramp3 accel;            /* the acceleration of the hydrostatic load */
    fbf__ramp1 density;          /* the density of the hydrostatic load */
    fbf__ramp1 volume;           /* the enclosed volume */
    /* Tools (NULL until the first tool). */
    double *contact_force;       /* 0-based 3N: the tools' forces on the vertices */
    int *contact_tool;           /* [N] the slot of the tool pushing vertex i, -1: none */
    double *stick_point;         /* 0-based 3N: where vertex i holds on its sticking tool */
    int *stick_tool;             /* [N] the sticking tool vertex i holds on, -1: none */
    fbf__tool_state *tool;       /* [tool_capacity] per tool slot */
    int tool_slots, tool_capacity;
    /* Grabs (src/body_grab.c; NULL until the first grab). A grab's vertices are fixed on every
     * axis and prescribed grab_base + weight times its displacement in shift.target. */
    fbf__grab *grab;             /* [grab_capacity] per grab slot */
    int grab_slots, grab_capacity;
    int *grab_of;                /* [N] the slot holding vertex i, -1: none */
    int *grab_next;              /* [N] the next vertex (0-based, ascending) of its slot, -1 */
    double *grab_weight;         /* [N] its weight w (0 when not held) */
    double *grab_base;           /* 0-based 3N: its displacement when grabbed (0 after reset) */
    /* The supports' reactions (src/reactions.c). */
    double *reaction;            /* 0-based 3N: each fixed axis's force on its support */
    double *reaction_loads;      /* linear: 0-based 3N, the loads at the fixed axes since the
                                    last change of the fixed set */
    double *reaction_base;       /* linear: 0-based 3N, the displacement at that change */
    double reaction_base_pressure;
    int reaction_moved;          /* linear: a step since then */
    /* Nonlinear mode's CG guesses (live: the system's arrays; NULL before its first solve). */
    double *guess[FBF__GUESSES]; /* [1..N] each */
    int guess_valid;
    double guess_SZ;
    fbf_step_stats stats;        /* of the last step (a failed one's too: not restored) */
    /* Re-culling (recull): the kept-fiber bitset of the current shape. */
    unsigned char *kept;
    long kept_pairs;
    /* 3 F, per face edge: how often its two faces passed through each other (src/step_checks.c). */
    signed char *winding;
} fbf__state;

/* The snapshot's arrays of a step's fields for what src holds now (allocating only those it
 * lacks or that grew: called again after the first tool or more tool slots). FBF_E_NOMEM leaves
 * what it had. */
fbf_status fbf__state_reserve_like(fbf__state *snapshot, const fbf__state *src,
                                   const fbf_allocator *a);
/* A step's fields of the live state into the snapshot (reserved like it), at the step's start;
 * and back, when it fails. */
void fbf__state_save(fbf__state *snapshot, const fbf__state *live);
void fbf__state_restore(fbf__state *live, const fbf__state *snapshot);
/* Every field a copy of a body takes (the step's and the host's, such as the loads' targets)
 * into `to`, a new body's live state of the same layout. Tools are not copied. */
void fbf__state_copy(fbf__state *to, const fbf__state *from);
/* FNV-1a of the fields that make the state's identity: shape, pressure, applied loads. */
uint64_t fbf__state_hash(const fbf__state *s);
/* No load applied and no target, no reaction, no contact (the shape, volume, density, tool
 * poses and the guesses are the caller's to set). */
void fbf__state_reset(fbf__state *s);
/* The arrays a state owns (a snapshot all; the live one all but the borrowed ones). */
void fbf__state_free(fbf__state *s, const fbf_allocator *a);
#endif
