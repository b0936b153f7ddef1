/* fbf_mesh_dome: a closed dome on a flat disc, the breast-on-chest-wall test shape. */
#include "common.h"

#include <limits.h>
#include <math.h>
#include <string.h>

/* Vertex numbering: ring 0 is the rim; dome ring k (1..rings-1) and base ring k follow; then the
 * apex and the centre. */
static int rim(int segments, int j) { return j % segments; }
static int dome_ring(int segments, int k, int j)
{
    return k == 0 ? rim(segments, j) : k * segments + j % segments;
}
static int base_ring(int segments, int rings, int k, int j)
{
    return k == 0 ? rim(segments, j) : (rings - 1 + k) * segments + j % segments;
}

static void put(double *xyz, int v, double x, double y, double z)
{
    xyz[3 * v] = x;
    xyz[3 * v + 1] = y;
    xyz[3 * v + 2] = z;
}

static void place_vertices(int segments, int rings, double radius, double height, double *xyz)
{
    const double pi = 3.14159265358979323846;
    int k, j;
    for (k = 0; k < rings; k++)
        for (j = 0; j < segments; j++) {
            double theta = 2 * pi * j / segments, phi = 0.5 * pi * k / rings;
            double r = radius * cos(phi), rb = radius * (1.0 - (double)k / rings);
            put(xyz, dome_ring(segments, k, j), r * cos(theta), r * sin(theta), height * sin(phi));
            if (k > 0)
                put(xyz, base_ring(segments, rings, k, j), rb * cos(theta), rb * sin(theta), 0);
        }
    put(xyz, segments * (2 * rings - 1), 0, 0, height); /* apex */
    put(xyz, segments * (2 * rings - 1) + 1, 0, 0, 0);  /* centre of the base */
}

static int *tri(int *t, int a, int b, int c)
{
    t[0] = a;
    t[1] = b;
    t[2] = c;
    return t + 3;
}

/* Outward orientation: the dome faces up and out, the base faces down (-z). */
static void connect(int segments, int rings, int *t)
{
    const int apex = segments * (2 * rings - 1), centre = apex + 1;
    int k, j;
    for (k = 0; k + 1 < rings; k++)
        for (j = 0; j < segments; j++) {
            int a = dome_ring(segments, k, j), b = dome_ring(segments, k, j + 1);
            int c = dome_ring(segments, k + 1, j), d = dome_ring(segments, k + 1, j + 1);
            int e = base_ring(segments, rings, k, j), f = base_ring(segments, rings, k, j + 1);
            int g = base_ring(segments, rings, k + 1, j);
            int h = base_ring(segments, rings, k + 1, j + 1);
            t = tri(tri(t, a, b, d), a, d, c);
            t = tri(tri(t, e, h, f), e, g, h);
        }
    for (j = 0; j < segments; j++) {
        t = tri(t, dome_ring(segments, rings - 1, j), dome_ring(segments, rings - 1, j + 1), apex);
        t = tri(t, base_ring(segments, rings, rings - 1, j + 1),
                base_ring(segments, rings, rings - 1, j), centre);
    }
}

fbf_status fbf_mesh_dome(int segments, int rings, double radius, double height,
                         const fbf_allocator *allocator, fbf_mesh *out)
{
    long long bands;
    int nv, nt;
    if (!out) return FBF_E_INVALID_ARGUMENT;
    memset(out, 0, sizeof *out);
    if (segments < 3 || rings < 2 || segments > 100000 || rings > 100000 ||
        !(radius > 0.0) || !(height > 0.0) || !fbf__is_finite(radius) || !fbf__is_finite(height))
        return FBF_E_INVALID_ARGUMENT;
    /* counted in long long (65536 segments and 32769 rings wrapped an int to 65538 vertices):
     * 3 nt indices must fit an int, as every index of the mesh does */
    bands = (long long)segments * (2LL * rings - 1);
    if (2 * bands > INT_MAX / 3) return FBF_E_INVALID_ARGUMENT;
    nv = (int)bands + 2;
    nt = (int)(2 * bands);
    out->allocator = fbf__allocator_or_default(allocator);
    out->positions = fbf__calloc(&out->allocator, 3 * (size_t)nv, sizeof(double));
    out->triangles = fbf__calloc(&out->allocator, 3 * (size_t)nt, sizeof(int));
    if (!out->positions || !out->triangles) {
        fbf__free(&out->allocator, out->positions);
        fbf__free(&out->allocator, out->triangles);
        memset(out, 0, sizeof *out);
        return FBF_E_NOMEM;
    }
    out->vertex_count = nv;
    out->triangle_count = nt;
    place_vertices(segments, rings, radius, height, out->positions);
    connect(segments, rings, out->triangles);
    return FBF_OK;
}
