/* Bounding-volume hierarchy over a triangle mesh, for the segment queries of fiber culling
 * (docs/method.md, "Concave objects", rule 2: does fiber s_i s_j cross a triangle not touching i
 * or j).
 *
 * - Axis-aligned boxes in one flat node array, root at 0; an inner node's children are adjacent
 *   (left at `first`, right at `first + 1`) and always after their parent.
 * - Split: binned SAH (surface area heuristic: 16 bins of triangle centroids on each axis, cost
 *   area(left) * count(left) + area(right) * count(right) over the triangles' boxes), down to
 *   leaves of at most FBF__BVH_LEAF triangles. Where SAH finds no split (all centroids in one bin)
 *   or from depth 32 on, the exact median along the longest centroid axis, which halves: the
 *   depth stays at most 32 + 29 < FBF__BVH_MAX_DEPTH whatever the mesh. SAH rather than the
 *   median throughout because its trees answer the culling's queries faster (CHANGELOG.md).
 * - The triangles are stored in leaf order with their corners and prepared segtri data, so a
 *   leaf's triangles sit together in memory.
 * - Each leaf box is the union of its triangles' fbf__segtri_box (the tolerance region R(T) of
 *   segtri.h) plus a rounding margin of 64 DBL_EPSILON * (largest |coordinate| of the mesh), and
 *   the slab test is inclusive: no triangle that fbf__segtri_hits would report is ever pruned for
 *   segments whose coordinates are within that largest |coordinate| (for instance segments
 *   between mesh vertices). The query therefore answers exactly as testing every triangle.
 * - Traversal is iterative with a fixed stack of FBF__BVH_MAX_DEPTH + 2 entries (no recursion).
 * Memory: every array through the allocator given to fbf__bvh_build. */
#ifndef FBF_BVH_H
#define FBF_BVH_H

#include "fiberfluid.h"
#include "segtri.h"

#define FBF__BVH_LEAF 4
#define FBF__BVH_MAX_DEPTH 64

typedef struct fbf__bvh_node {
    double box[6];  /* lower x, y, z, then upper x, y, z */
    int first; /* inner: index of the left child; leaf: first slot of its triangles */
    int count; /* leaf: number of triangles (1..FBF__BVH_LEAF); inner: 0 */
} fbf__bvh_node;

typedef struct fbf__bvh {
    int vertex_count;
    int triangle_count;
    int node_count;        /* 0 for a mesh without triangles */
    int depth;             /* edges on the longest root-to-leaf path */
    fbf__bvh_node *nodes;
    int *order;            /* slot -> index of the triangle in the build input */
    int *corners;          /* 3 vertex indices per slot */
    fbf__segtri *tris;     /* prepared triangle per slot */
    double margin;         /* rounding margin added to every leaf box */
    fbf_allocator allocator;
} fbf__bvh;

/* Builds *bvh over triangle_count triangles (3 vertex indices each, 0-based, < vertex_count)
 * with vertices xyz (3 per vertex). On failure *bvh is zeroed and nothing is leaked:
 * FBF_E_INVALID_ARGUMENT (NULL, negative count, index out of range), FBF_E_NOT_FINITE (a
 * coordinate of a vertex some triangle uses) or FBF_E_NOMEM. Deterministic. */
fbf_status fbf__bvh_build(fbf__bvh *bvh, int vertex_count, const double *xyz,
                          int triangle_count, const int *tri, const fbf_allocator *allocator);

/* New positions, same triangles (nonlinear mode): recomputes the prepared triangles and every box
 * bottom-up, keeping the tree. Always correct (boxes stay conservative); after large motions a
 * rebuild (fbf__bvh_free + fbf__bvh_build) gives a tighter tree. No allocation.
 * FBF_E_INVALID_ARGUMENT (NULL) or FBF_E_NOT_FINITE (a coordinate); on failure nothing changes. */
fbf_status fbf__bvh_refit(fbf__bvh *bvh, const double *xyz);

/* Releases the arrays and zeroes *bvh. NULL or a zeroed bvh is a no-op. */
void fbf__bvh_free(fbf__bvh *bvh);

/* 1 when segment pq hits (fbf__segtri_hits) a triangle that has neither vertex i nor vertex j as
 * a corner, else 0. Pass -1 for i or j to skip nothing on that side. Stops at the first hit. */
int fbf__bvh_segment_hits(const fbf__bvh *bvh, const double p[3], const double q[3], int i,
                          int j);

/* Many segments from one vertex at once (a fan), for the culling's N - 1 queries per vertex.
 * The fan is traversed together (packet traversal): each node's box is tested against the list of
 * the fan's segments that met its parent, in one tight loop, and only the survivors go down. The
 * answers are those of fbf__bvh_segment_hits, segment by segment (the box tests are as
 * conservative), at a fraction of the cost. fbf__bvh_fan holds the scratch space. */
typedef struct fbf__bvh_fan {
    int capacity;  /* segments per call */
    int levels;    /* lists kept, one per tree level: the bvh's depth + 1 */
    double *inv;   /* 3 capacity: 1 / (q - p) per axis, axis-major */
    int *lists;    /* levels * capacity segment numbers */
    fbf_allocator allocator;
} fbf__bvh_fan;

/* Scratch for fans of up to capacity segments over bvh (valid until bvh is rebuilt; a refit
 * keeps the depth). On failure *fan is zeroed: FBF_E_INVALID_ARGUMENT or FBF_E_NOMEM. */
fbf_status fbf__bvh_fan_init(fbf__bvh_fan *fan, const fbf__bvh *bvh, int capacity,
                             const fbf_allocator *allocator);
void fbf__bvh_fan_free(fbf__bvh_fan *fan);

/* hit[k] = fbf__bvh_segment_hits(bvh, xyz + 3 i, xyz + 3 targets[k], i, targets[k]) for
 * k = 0..count-1 (0 or 1). xyz: the positions the bvh was built or refitted from.
 * FBF_E_INVALID_ARGUMENT: NULL, i or a target out of range, count above the fan's capacity, or
 * a fan made for a shallower tree. */
fbf_status fbf__bvh_fan_hits(const fbf__bvh *bvh, fbf__bvh_fan *fan, const double *xyz, int i,
                             int count, const int *targets, unsigned char *hit);

#endif
