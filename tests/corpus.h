/* Segmentation-style test meshes for the corpus suite (tests/test_corpus.c), test code only.
 *
 * corpus_blob makes what a segmentation pipeline makes of an organ: a voxel label map of a blob
 * (a union of a few random ellipsoids and capsules from a seed, all containing the grid's
 * centre, on a grid of `grid` voxels per side with slices `slice` times as thick as the in-plane
 * spacing), its surface, and that surface decimated.
 *
 * The surface is extracted by marching tetrahedra (not marching cubes: no ambiguous case, so no
 * ambiguity rule is needed). Each cube of voxel centres is cut into the six tetrahedra of the
 * Freudenthal (Kuhn) triangulation around its main diagonal, the same in every cube, so the
 * tetrahedra of neighbouring cubes share their faces; a vertex is made at the midpoint of every
 * edge between a voxel inside and one outside (the label map is binary: no interpolation, so the
 * staircase of the slices stays), and each tetrahedron gives a triangle (one or three corners
 * inside) or a quad split into two (two inside), oriented by an exact integer test so that its
 * normal points from the inside corners to the outside ones. The result is the level set of a
 * piecewise-linear function at a regular value: closed, manifold and consistently oriented
 * outward. Before extraction the label map keeps its largest component and fills its cavities,
 * both under the triangulation's own adjacency (14 neighbours: the edge directions of the
 * tetrahedra), so the surface has one piece.
 *
 * Decimation: half-edge collapses (the kept vertex stays where it is, so every vertex stays a
 * voxel-edge midpoint and the stairs stay sharp where they are kept) in the order of the
 * quadric error (Garland and Heckbert 1997; planes weighted by area) until target_vertices
 * remain. A collapse is refused when it fails the link condition (the two vertices share other
 * neighbours than the two opposite the edge: it would pinch the surface; Dey et al. 1999), or
 * when a triangle that stays would turn over (its normal against its normal before), become
 * degenerate or fold against a neighbour by more than 120 degrees (a fin of two faces back to
 * back; the stairs of the slices turn by 90 degrees, 130 at a slice of 1.5). Nothing smooths:
 * the stairs and the slivers decimation leaves are what a segmentation mesh has. Edge collapses
 * with the link condition keep the topology, so a blob whose voxels make a sphere gives a mesh
 * of genus 0 (the tests assert it). Everything is deterministic from the def. */
#ifndef FBF_TEST_CORPUS_H
#define FBF_TEST_CORPUS_H

#include "fiberfluid.h"

typedef struct corpus_blob_def {
    unsigned long long seed; /* the blob's primitives, their sizes and poses */
    int grid;                /* voxels per side in-plane, 8 .. 64 (padded by one each side) */
    double slice;            /* slice thickness over in-plane spacing, 1 .. 4 (CT: 1 .. 3) */
    double spacing;          /* in-plane voxel size (mm, say), > 0 */
    int target_vertices;     /* decimate down to this many vertices; 0: not decimated */
} corpus_blob_def;

/* What corpus_blob did, for the tests' messages and the report. */
typedef struct corpus_blob_info {
    int primitives;          /* ellipsoids and capsules in the union */
    int voxels;              /* inside the blob, after keeping one component and filling */
    int dropped_voxels;      /* inside a primitive but in a smaller component (dropped) */
    int filled_voxels;       /* cavities filled */
    int extracted_vertices;  /* the marching tetrahedra's surface */
    int extracted_triangles;
    int collapses;           /* edge collapses done */
    int refused_link;        /* collapses refused by the link condition (counted at each try) */
    int refused_flip;        /* refused because a triangle would turn over or degenerate */
} corpus_blob_info;

/* Makes the blob's mesh into *out (malloc'ed; free with fbf_mesh_free); info may be NULL.
 * FBF_E_INVALID_ARGUMENT for a def out of range, FBF_E_NOMEM, FBF_E_BAD_MESH when no voxel is
 * inside. On failure *out is zeroed. */
fbf_status corpus_blob(const corpus_blob_def *def, fbf_mesh *out, corpus_blob_info *info);

/* Thresholds of corpus_measure. */
#define CORPUS_SLIVER_DEGREES 10.0 /* a triangle whose smallest angle is under this */
#define CORPUS_CREASE_DEGREES 60.0 /* an edge whose two faces' normals differ by more */

/* The shape of a closed mesh, as the tests and the report count it. */
typedef struct corpus_stats {
    int euler;           /* V - E + F (2 for genus 0); edges counted as distinct vertex pairs */
    int slivers;         /* triangles whose smallest angle is under CORPUS_SLIVER_DEGREES */
    int creases;         /* edges whose faces' normals turn by more than CORPUS_CREASE_DEGREES */
    double min_angle;    /* the smallest angle of any triangle, degrees */
    double max_turn;     /* the largest angle between the normals of two faces of an edge */
    double mean_edge;    /* mean edge length */
} corpus_stats;

/* Measures m (a closed mesh whose edges each have two triangles); FBF_E_NOMEM or FBF_OK. */
fbf_status corpus_measure(const fbf_mesh *m, corpus_stats *s);

#endif
