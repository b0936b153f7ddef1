/* What fbf_mesh_check (src/mesh_check.c) shares with fbf_mesh_quality (src/mesh_quality.c): the
 * argument check, which triangles are sound, and the edges as sorted triangle edge uses. */
#ifndef FBF_MESH_CHECK_H
#define FBF_MESH_CHECK_H

#include "validate.h"

/* One use of an edge by a triangle. */
typedef struct fbf__edge_use {
    int lo, hi;   /* vertex numbers, lo < hi */
    int tri;      /* the triangle that uses the edge */
    int corner;   /* the edge runs from the triangle's corner `corner` to the next one */
    int forward;  /* 1 when the triangle runs lo -> hi */
} fbf__edge_use;

/* The mesh's arrays as a view. */
fbf__mesh_view fbf__mesh_view_of(const fbf_mesh *m);

/* FBF_OK when the mesh's arrays can be read (and tol is finite and >= 0), else
 * FBF_E_INVALID_ARGUMENT with "fn: what" in message[0..size-1]. */
fbf_status fbf__mesh_arguments(const char *fn, const fbf_mesh *m, double tol, char *message,
                               size_t size);

/* sound[t] (triangle_count entries) = 0 for the triangles fbf_mesh_check measures as sound:
 * three distinct vertices in range, finite corners, not degenerate (area above 1e-12 of the
 * bounding box diagonal squared), not a duplicate of an earlier one; nonzero for the others.
 * *diag: that bounding box diagonal (of the finite vertices; 0 when they all coincide). */
fbf_status fbf__mesh_sound_triangles(const fbf__mesh_view *m, const fbf_allocator *a,
                                     unsigned char *sound, double *diag);

/* The edge uses of the triangles tri[3 t ..] with kind[t] == 0 (kind NULL: all), sorted by edge
 * (then triangle and corner). *out (*count entries) is the caller's to free with fbf__free;
 * FBF_E_NOMEM leaves it NULL. */
fbf_status fbf__sorted_edge_uses(const int *tri, int triangle_count, const unsigned char *kind,
                                 const fbf_allocator *a, fbf__edge_use **out, int *count);
/* The end of the run of uses of the edge of e[start] (e sorted by edge, n entries). */
int fbf__edge_run_end(const fbf__edge_use *e, int n, int start);

#endif
