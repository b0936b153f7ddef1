/* Validation of host meshes (0-based). */
#ifndef FBF_VALIDATE_H
#define FBF_VALIDATE_H

#include "fiberfluid.h"

typedef struct fbf__mesh_view {
    int vertex_count;
    const double *positions; /* 3 * vertex_count */
    int triangle_count;
    const int *triangles;    /* 3 * triangle_count */
} fbf__mesh_view;

/* FBF_OK, or the first problem found (FBF_E_NOT_FINITE, FBF_E_BAD_MESH, FBF_E_NOMEM) with a
 * message in err naming it: non-finite coordinate, index out of range, repeated vertex in a
 * triangle, zero area, repeated triangle, an edge not used by exactly two triangles, two
 * triangles running an edge the same way, a vertex no triangle uses, two vertices at one place,
 * non-positive enclosed volume. Needs triangle indices checked before positions are read. */
fbf_status fbf__validate_mesh(const fbf__mesh_view *m, const fbf_allocator *a, char *err,
                              size_t size);
/* Signed enclosed volume, sum det(a, b, c) / 6 (positive for outward triangles). */
double fbf__mesh_volume(const fbf__mesh_view *m);

#endif
