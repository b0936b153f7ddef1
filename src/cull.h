/* Fiber culling for concave objects (docs/method.md, "Concave objects"): which bulk fibers
 * (every pair of vertices, Eq. 6) stay inside the object.
 *
 * A fiber i-j (i != j) is kept when i and j are corners of one face (this includes every mesh
 * edge): such fibers lie on the surface and are kept without testing. Otherwise it is dropped when
 *   (1) it leaves i outward: some face k touching i has A_k . (s_j - s_i) > eps |A_k| |s_j - s_i|,
 *       or it leaves j outward (the same with i and j swapped), eps = FBF__CULL_OUTWARD_EPS; or
 *   (2) the segment s_i s_j hits a triangle that touches neither i nor j, by the rule of
 *       segtri.h: crossing, touching an edge or vertex, or lying in the plane and overlapping all
 *       count (the fiber leaves or grazes the surface).
 * The cheap rule (1) runs first; it rejects most fibers outside a concave object, and only the
 * survivors are tested against the triangles (all fibers of one vertex in one BVH fan).
 *
 * eps. The paper's rule (1) is A_k . (s_j - s_i) > 0. Rounding in double alone would need an eps
 * of about 1e-12, but meshes come from files with 6 or 7 significant digits, whose quads may be
 * folded by microradians where they are flat in intent: with a tiny eps rule (1) would drop the
 * diagonals of such quads, which leave the surface by a few millionths of their length. eps =
 * 1e-5 (a cosine: 6e-4 degrees) treats them as flat, and on organ meshes keeps a few to a few
 * hundred more fibers (of about a million) than 1e-9 would (the counts: docs/method.md, "Concave
 * objects"). Fibers along a face's plane (across a planar quad split in two, say) are then judged
 * by rule (2) alone.
 *
 * Rule (1) is the exact interior test at a convex vertex; at a saddle or concave vertex it is
 * stricter than "the fiber starts into the solid" (it asks for the fiber to lie below every face
 * plane at the vertex), so it also drops some fibers that stay inside: the paper's rule, kept as
 * written. Given rule (2), the test at the second end only saves queries: a segment can leave the
 * solid through a face incident to its end only by lying in that face's plane.
 *
 * Cost: N (N - 1) / 2 pairs; each survivor of rule (1) costs one BVH segment query (bvh.h), about
 * log N' box tests, or N' triangle tests by brute force (the test oracle). The BVH answer is the
 * brute-force answer exactly (bvh.h), so both give the same kept set, bit for bit.
 * Single-threaded, deterministic. Every allocation through the allocator. */
#ifndef FBF_CULL_H
#define FBF_CULL_H

#include "fiberfluid.h"

#include <stddef.h>

/* Rule (1)'s tolerance: the cosine of the angle above a face's plane up to which a fiber does
 * not count as leaving through that face (see above). */
#define FBF__CULL_OUTWARD_EPS 1e-5

/* Largest vertex_count: vertex_count^2 bits and the pair count then fit 32-bit integers. */
#define FBF__CULL_MAX_VERTICES 46340

/* Bytes of the bitset for vertex_count vertices: ceil(vertex_count^2 / 8). */
size_t fbf__cull_bitset_bytes(int vertex_count);

/* Bit u * vertex_count + v of the bitset: byte (bit / 8), bit (bit % 8) counted from the least
 * significant. */
int fbf__cull_is_kept(const unsigned char *kept, int vertex_count, int u, int v);

/* Writes the kept fibers of the closed, outward-oriented mesh into kept:
 *   vertex_count vertices xyz (3 doubles each), 1 <= vertex_count <= FBF__CULL_MAX_VERTICES;
 *   triangle_count >= 0 triangles tri (3 vertex indices each, 0-based, counter-clockwise seen
 *   from outside); a: NULL for malloc/free;
 *   kept: fbf__cull_bitset_bytes(vertex_count) bytes from the caller. For a kept fiber u-v both
 *   bits (u, v) and (v, u) are set; the diagonal never is. *kept_count receives the number of
 *   kept fibers (unordered pairs).
 * brute_force != 0 tests rule (2) against every triangle instead of the BVH (slow; the oracle).
 * Errors: FBF_E_INVALID_ARGUMENT (NULL, count out of range, index out of range),
 * FBF_E_NOT_FINITE (a coordinate), FBF_E_NOMEM. On any failure kept is all zero (when not NULL)
 * and *kept_count is 0 (when not NULL), and nothing is leaked. */
fbf_status fbf__cull_fibers(int vertex_count, const double *xyz, int triangle_count,
                            const int *tri, const fbf_allocator *a, int brute_force,
                            unsigned char *kept, long *kept_count);

#endif
