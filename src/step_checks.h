/* What makes an increment's result no longer a body (docs/method.md, "Stepping schemes"):
 * inverted triangles and runaway vertices. The step fails such an increment with FBF_E_DIVERGED
 * (src/body_step.c). */
#ifndef FBF_STEP_CHECKS_H
#define FBF_STEP_CHECKS_H

#include "fiberfluid/paper.h"

/* *out = 3 ints per face (0-based): out[3k + e] is the face across edge e (corners e, e + 1) of
 * face k, for a mesh that passed validation (each edge has exactly two faces, running it
 * opposite ways). Allocated with a; FBF_E_NOMEM, FBF_E_BAD_MESH for an edge without a partner. */
fbf_status fbf__face_neighbours(const fbf_paper *p, const fbf_allocator *a, int **out);

/* The first face (1-based) that the increment inverted, or 0. rest[d][i] are the rest
 * positions, start[d][k] the face area vectors and start_pos[d][i] the positions at the start
 * of the increment, p's PerpendicularFace* and X, Y, Z those now. A face is inverted when
 *   - it turned over within the increment: its normal turned by 90 degrees or more against its
 *     own last accepted orientation, unless it was a sliver at rest (height over its longest
 *     edge under 5 % of that edge: turning over in place, it moves the surface by less than
 *     5 % of that edge), or
 *   - it and a face across one of its edges, both of fair shape at rest (no sliver), are folded
 *     through each other: their bending angle (between the two normals, signed about the
 *     edge, tracked since rest in winding[3k + e], face k 0-based, edge e) has gone past 180
 *     degrees, where the two faces lie on each other, so far that the lower of their rest
 *     heights over the edge, turned that far past the other's plane, reaches more than 5 % of
 *     the edge's rest length beyond it (all of the height once past by 90 degrees): between
 *     equilateral faces ~3 degrees past the fold. A sliver's normal is no measure of where it
 *     lies (its apex moved by its height turns it over), so a sliver at rest is tested through
 *     its vertices' fair faces only.
 * A crease or a sliver that is sharp or near-folded at rest is thus no fold until it folds
 * through by that margin; a face pointing against the sum of its neighbours' normals is not,
 * by itself, a fold (0.3.0-0.5.0 refused that). next[3k + e]: the windings after the increment
 * (each edge from its lower-numbered face; the caller keeps them when it takes the increment).
 * The bending angle is taken to change by less than 180 degrees per increment. */
int fbf__first_inverted_face(const fbf_paper *p, const int *neighbours, double *const rest[3],
                             double *const start[3], double *const start_pos[3],
                             const signed char *winding, signed char *next);

/* The windings a check among some faces changed: out->at[k] (a winding index) became out->to[k],
 * k < count (the arrays hold 3 F). */
typedef struct fbf__winding_changes {
    int *at;
    signed char *to;
    int count;
} fbf__winding_changes;

/* fbf__first_inverted_face's test on faces[0..count-1] (1-based, seen[k] == stamp for each of
 * them) and the hinges across their edges, the area vectors from the positions (start_pos and
 * p's X, Y, Z: p's geometry is not read). The answer is the whole check's when no other face or
 * hinge can have turned (src/body_frame.c, fold_slack): the lowest flipped face, else the lowest
 * folded hinge's face, or 0; the windings that changed go to *out. */
int fbf__first_inverted_face_among(const fbf_paper *p, const int *neighbours,
                                   double *const rest[3], double *const start_pos[3],
                                   const signed char *winding, const int *faces, int count,
                                   const int *seen, int stamp, fbf__winding_changes *out);

/* The vertex (1-based) that moved furthest from start[d][i] to p's positions, and the
 * distance in *moved. */
int fbf__furthest_moved(const fbf_paper *p, double *const start[3], double *moved);

#endif
