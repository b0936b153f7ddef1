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

/* The first face (1-based) that the increment inverted, or 0. start[d][k] are the face area
 * vectors at the start of the increment, p's PerpendicularFace* those now. A face is inverted
 * when its normal turned by more than 90 degrees within the increment, or when it now points
 * against the sum of its three edge neighbours' unit normals and did not at the start (a fold;
 * a shape that already had such a face may keep it). */
int fbf__first_inverted_face(const fbf_paper *p, const int *neighbours, double *const start[3],
                             double *const unit[3]); /* unit: scratch, 3 x [1..NFaces] */

/* The vertex (1-based) that moved furthest from start[d][i] to p's positions, and the
 * distance in *moved. */
int fbf__furthest_moved(const fbf_paper *p, double *const start[3], double *moved);

#endif
