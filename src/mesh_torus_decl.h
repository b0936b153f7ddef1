/* Declaration of the torus generator (src/mesh_torus.c), to move into include/fiberfluid.h beside
 * the other generators. */
#ifndef FBF_MESH_TORUS_DECL_H
#define FBF_MESH_TORUS_DECL_H

#include "fiberfluid.h"

/* A torus about the z axis: the circle of radius major_radius in the plane z = 0, swept by a tube
 * of radius minor_radius (0 < minor_radius < major_radius). segments (>= 3) vertices around the
 * main circle times rings (>= 3) around the tube: segments*rings vertices and 2 segments*rings
 * triangles, closed, outward oriented, genus 1 (a concave object: NOTES.md, "Concave objects").
 * Vertex s*rings + k is at angle 2 pi s/segments around z and 2 pi k/rings around the tube
 * (k = 0 on the outer equator, rising towards +z):
 *   ((R + r cos phi) cos theta, (R + r cos phi) sin theta, r sin phi).
 * Each quad between two neighbouring segments and rings is planar (an isosceles trapezoid) and is
 * split along its diagonal from (s, k) to (s + 1, k + 1). On failure *out is left zeroed. */
FBF_API fbf_status fbf_mesh_torus(double major_radius, double minor_radius, int segments,
                                  int rings, const fbf_allocator *allocator, fbf_mesh *out);

#endif
