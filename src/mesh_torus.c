/* The torus generator (declared in fiberfluid.h): a closed genus-1 surface, the simplest
 * concave test object for fiber culling (docs/method.md, "Concave objects"). */
#include "fiberfluid.h"

#include "common.h"

#include <limits.h>
#include <math.h>
#include <string.h>

#define TWO_PI 6.28318530717958647692

static fbf_status check_args(double major, double minor, int segments, int rings,
                             fbf_mesh *out)
{
    if (out) memset(out, 0, sizeof *out);
    if (!out || !fbf__is_finite(major) || !fbf__is_finite(minor)) return FBF_E_INVALID_ARGUMENT;
    if (!(minor > 0) || !(major > minor) || segments < 3 || rings < 3)
        return FBF_E_INVALID_ARGUMENT;
    if (segments > INT_MAX / 6 / rings) return FBF_E_INVALID_ARGUMENT; /* 3 * 2 s r indices */
    return FBF_OK;
}

static void set_vertices(double major, double minor, int segments, int rings, double *xyz)
{
    int s, k;
    for (s = 0; s < segments; s++) {
        double theta = TWO_PI * s / segments, ct = cos(theta), st = sin(theta);
        for (k = 0; k < rings; k++) {
            double phi = TWO_PI * k / rings, radial = major + minor * cos(phi);
            double *v = xyz + 3 * ((size_t)s * rings + k);
            v[0] = radial * ct;
            v[1] = radial * st;
            v[2] = minor * sin(phi);
        }
    }
}

/* Quad (s, k), (s+1, k), (s+1, k+1), (s, k+1) as (00, 10, 11) and (00, 11, 01): counter-clockwise
 * seen from outside, since d/dtheta x d/dphi points out of the tube. */
static void set_triangles(int segments, int rings, int *tri)
{
    int s, k;
    for (s = 0; s < segments; s++) {
        int s1 = (s + 1) % segments;
        for (k = 0; k < rings; k++) {
            int k1 = (k + 1) % rings;
            int v00 = s * rings + k, v10 = s1 * rings + k, v11 = s1 * rings + k1;
            int v01 = s * rings + k1;
            int *t = tri + 6 * ((size_t)s * rings + k);
            t[0] = v00;
            t[1] = v10;
            t[2] = v11;
            t[3] = v00;
            t[4] = v11;
            t[5] = v01;
        }
    }
}

fbf_status fbf_mesh_torus(double major_radius, double minor_radius, int segments, int rings,
                          const fbf_allocator *allocator, fbf_mesh *out)
{
    fbf_status st = check_args(major_radius, minor_radius, segments, rings, out);
    fbf_allocator al;
    int nv, nt;
    if (st != FBF_OK) return st;
    al = fbf__allocator_or_default(allocator);
    nv = segments * rings;
    nt = 2 * nv;
    out->positions = fbf__calloc(&al, 3 * (size_t)nv, sizeof(double));
    out->triangles = fbf__calloc(&al, 3 * (size_t)nt, sizeof(int));
    if (!out->positions || !out->triangles) {
        fbf__free(&al, out->positions);
        fbf__free(&al, out->triangles);
        memset(out, 0, sizeof *out);
        return FBF_E_NOMEM;
    }
    set_vertices(major_radius, minor_radius, segments, rings, out->positions);
    set_triangles(segments, rings, out->triangles);
    out->vertex_count = nv;
    out->triangle_count = nt;
    out->allocator = al;
    return FBF_OK;
}
