/* Lean drag frames (src/body_frame.c): a linear-mode increment whose loads sit on one vertex,
 * taken as a point of a fixed low-dimensional space of shapes instead of by whole-body passes.
 *
 * Since a reference shape x_r (the frame's first, or the last non-frame shape) every frame's
 * shape is x = x_r + sum_j beta_j d_j over the dragged vertex's three response columns and the
 * pressure response Z (docs/method.md, Eq. 13): its positions are one O(N) combination, its
 * exact volume a cubic polynomial in beta whose coefficients one pass over the faces gives at
 * the reference, and its fold check needs only the faces that moved enough to turn (the bound:
 * body_frame.c, fold_slack). */
#ifndef FBF_FRAME_H
#define FBF_FRAME_H

#include "step_checks.h"

#include <stddef.h>

enum { FBF__FRAME_DIRECTIONS = 4 }; /* the vertex's three columns and Z */

/* What a step may change of the frames' state: saved with the step, put back when it fails
 * (the reference buffers are two, so that a failed step that made a new reference leaves the
 * old one as it was). */
typedef struct fbf__frame_live {
    int valid;      /* the shape now is ref[cur] + sum beta_j d_j */
    int cur;        /* the reference buffer in use (0 or 1) */
    int vertex;     /* the dragged vertex (1-based) its columns are of */
    int generation; /* the factor's (sys.generation) the columns and Z are of */
    int frames;     /* frames since the reference (its rounding grows with them) */
    int renew_fold; /* the next frame makes a new fold order (the check took every face, or a
                       failed step may have left the order of a shape it rolled back) */
    double beta[FBF__FRAME_DIRECTIONS];
    double fold_beta[FBF__FRAME_DIRECTIONS]; /* beta at the fold order's shape */
    double reach[FBF__FRAME_DIRECTIONS]; /* max |beta_j - fold_beta_j| over the frames since */
    double pressure; /* the pressure at the reference */
} fbf__frame_live;

/* A face and how fast its corners move apart against its slack (body_frame.c, fold_slack):
 * kappa_f, its sort key, and G_j(f) / eps_f per direction, the bound itself (kept with the key:
 * a frame reads them in the order's sequence). */
typedef struct fbf__face_kappa {
    double kappa;
    double weight[FBF__FRAME_DIRECTIONS];
    int face;
} fbf__face_kappa;

/* One reference shape and the volume polynomial about it: V(x_r + sum beta_j d_j) =
 * (V0 + A_j beta_j + B_jl beta_j beta_l + C_jlm beta_j beta_l beta_m) / 6, summed over the
 * ordered indices. */
typedef struct fbf__frame_ref {
    double *x[3];   /* [1..N] the reference positions */
    double V0, A[FBF__FRAME_DIRECTIONS], B[FBF__FRAME_DIRECTIONS][FBF__FRAME_DIRECTIONS],
        C[FBF__FRAME_DIRECTIONS][FBF__FRAME_DIRECTIONS][FBF__FRAME_DIRECTIONS];
    /* the sums of the faces' |terms| of each coefficient (their rounding) */
    double V0_mag, A_mag[FBF__FRAME_DIRECTIONS],
        B_mag[FBF__FRAME_DIRECTIONS][FBF__FRAME_DIRECTIONS],
        C_mag[FBF__FRAME_DIRECTIONS][FBF__FRAME_DIRECTIONS][FBF__FRAME_DIRECTIONS];
    double floor;   /* the volume the rounding of the positions alone can change */
    /* The fold check's: the faces by kappa, largest first (of the fold order's shape); each
     * face's spread G_j / c_j of the directions; their scales c_j and largest |d_j|. */
    fbf__face_kappa *order; /* [F] */
    double *spread;         /* [4 F], face k's at 4 (k - 1) + j */
    int spread_made;        /* spread, scale and largest are of this reference's directions */
    double scale[FBF__FRAME_DIRECTIONS], largest[FBF__FRAME_DIRECTIONS];
} fbf__frame_ref;

/* The fold check's scratch (which faces it takes changes no result: not saved). */
typedef struct fbf__frame_fold {
    int count;             /* faces the last frame checked */
    int *face_seen;        /* [1..F] stamp of the frame that checked it */
    int stamp;
    int *faces;            /* [F] the faces a frame checks */
    fbf__winding_changes changes; /* the windings the frame changed (3 F room) */
} fbf__frame_fold;

typedef struct fbf__frame {
    fbf__frame_live live, saved;
    fbf__frame_ref ref[2];
    fbf__frame_fold fold;
    int stale_geometry; /* p's geometry is not of the shape now (a frame skipped it) */
} fbf__frame;

#endif
