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

/* A triangle's vertex numbers in increasing order, and which triangle it is. */
typedef struct fbf__triple {
    int v[3];
    int triangle;
} fbf__triple;
/* The triples of the triangles tri[3 t ..] (those with skip[t] == 0; skip NULL: all), sorted by
 * vertices then triangle, so that triangles with the same three vertices are neighbours.
 * *out (count entries) is the caller's to free with fbf__free; FBF_E_NOMEM leaves it NULL. */
fbf_status fbf__sorted_triples(const int *tri, int triangle_count, const unsigned char *skip,
                               const fbf_allocator *a, fbf__triple **out, int *count);
/* A triangle surface in either layout, read through strides: coordinate d (0 x, 1 y, 2 z) of
 * vertex i is coord[d][i * vertex_stride], corner c (0, 1, 2) of triangle t (0 <= t <
 * triangle_count) is corner[c][t * triangle_stride], a vertex index into coord. The host mesh
 * (0-based, interleaved): coord[d] = positions + d, vertex_stride 3, corner[c] = triangles + c,
 * triangle_stride 3. The paper's arrays (1-based, per axis): coord = X, Y, Z, vertex_stride 1,
 * corner[c] = V[c + 1] + 1, triangle_stride 1. */
typedef struct fbf__surface {
    const double *coord[3];
    int vertex_stride;
    const int *corner[3];
    int triangle_stride;
    int triangle_count;
} fbf__surface;

/* Signed enclosed volume (positive for outward triangles) by the divergence theorem, relative
 * to vertex origin o: V = sum_k (s_a - o) . A_k / 3, A_k = (s_b - s_a) x (s_c - s_a) / 2 the
 * area vector of triangle k = (a, b, c), computed as fbf__face_areas computes it
 * (fbf__triangle_area_vector): for the body, the bits of its stored A_k.
 * The A_k of a closed surface sum to 0, so every o gives V; one on the mesh keeps the products
 * small for a mesh far from the origin (world coordinates), where s_a . A_k would cancel
 * catastrophically. 0 for no triangles. */
double fbf__surface_volume(const fbf__surface *s, int origin);

#endif
