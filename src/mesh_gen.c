/* Mesh generators: the octahedron, the icosahedron and the icosphere (the icosahedron with each
 * triangle split into four, `subdivisions` times, new vertices pushed onto the sphere at every
 * level). Every triangle is counter-clockwise seen from outside; the vertex order is fixed: the
 * base vertices first, then each level's edge midpoints in the order their triangles are split. */
#include "common.h"

#include <math.h>
#include <string.h>

#define MAX_SUBDIVISIONS 7
#define PHI 1.61803398874989484820 /* golden ratio */

static const double octahedron_vertices[6][3] = {
    {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
static const int octahedron_faces[8][3] = {
    {0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};

static const double icosahedron_vertices[12][3] = {
    {-1, PHI, 0}, {1, PHI, 0}, {-1, -PHI, 0}, {1, -PHI, 0},
    {0, -1, PHI}, {0, 1, PHI}, {0, -1, -PHI}, {0, 1, -PHI},
    {PHI, 0, -1}, {PHI, 0, 1}, {-PHI, 0, -1}, {-PHI, 0, 1}};
static const int icosahedron_faces[20][3] = {
    {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
    {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
    {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
    {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};

/* Edge (lo, hi) -> index of its midpoint vertex; open addressing, lo < 0 marks a free slot. */
typedef struct edge_slot { int lo, hi, mid; } edge_slot;
typedef struct edge_map {
    edge_slot *slots;
    size_t mask; /* slot count - 1, a power of two minus one */
} edge_map;

static fbf_status check_args(double radius, fbf_mesh *out)
{
    if (out) memset(out, 0, sizeof *out);
    if (!out || !fbf__is_finite(radius) || radius <= 0) return FBF_E_INVALID_ARGUMENT;
    return FBF_OK;
}

/* dst = src scaled to length len. */
static void set_length(double *dst, const double *src, double len)
{
    double s = len / sqrt(src[0] * src[0] + src[1] * src[1] + src[2] * src[2]);
    dst[0] = src[0] * s;
    dst[1] = src[1] * s;
    dst[2] = src[2] * s;
}

/* A polyhedron from static tables, vertices moved to distance radius from the origin. */
static fbf_status from_tables(const double (*v)[3], int nv, const int (*f)[3], int nt,
                              double radius, const fbf_allocator *allocator, fbf_mesh *out)
{
    fbf_allocator al;
    fbf_status st = check_args(radius, out);
    int i;
    if (st != FBF_OK) return st;
    al = fbf__allocator_or_default(allocator);
    if ((st = fbf__mesh_alloc(&al, nv, nt, out)) != FBF_OK) return st;
    for (i = 0; i < nv; i++) set_length(out->positions + 3 * i, v[i], 1.0);
    for (i = 0; i < 3 * nv; i++) out->positions[i] *= radius; /* as fbf_mesh_icosphere does */
    memcpy(out->triangles, f, 3 * (size_t)nt * sizeof(int));
    return FBF_OK;
}

fbf_status fbf_mesh_octahedron(double radius, const fbf_allocator *allocator, fbf_mesh *out)
{
    return from_tables(octahedron_vertices, 6, octahedron_faces, 8, radius, allocator, out);
}

fbf_status fbf_mesh_icosahedron(double radius, const fbf_allocator *allocator, fbf_mesh *out)
{
    return from_tables(icosahedron_vertices, 12, icosahedron_faces, 20, radius, allocator, out);
}

/* The midpoint vertex of edge (a, b) on the unit sphere, made (appended to m) on first use. */
static int midpoint(edge_map *map, fbf_mesh *m, int a, int b)
{
    int lo = a < b ? a : b, hi = a < b ? b : a, k;
    size_t h = ((size_t)lo * 73856093u ^ (size_t)hi * 19349663u) & map->mask;
    double sum[3];
    while (map->slots[h].lo >= 0) {
        if (map->slots[h].lo == lo && map->slots[h].hi == hi) return map->slots[h].mid;
        h = (h + 1) & map->mask;
    }
    for (k = 0; k < 3; k++) sum[k] = m->positions[3 * lo + k] + m->positions[3 * hi + k];
    set_length(m->positions + 3 * (size_t)m->vertex_count, sum, 1.0);
    map->slots[h].lo = lo;
    map->slots[h].hi = hi;
    map->slots[h].mid = m->vertex_count;
    return m->vertex_count++;
}

/* Splits each of the nt triangles of old into four, written to m->triangles:
 * (a, b, c) -> (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca). */
static void subdivide(edge_map *map, const int *old, int nt, fbf_mesh *m)
{
    size_t i;
    int t;
    for (i = 0; i <= map->mask; i++) map->slots[i].lo = -1;
    for (t = 0; t < nt; t++) {
        const int *v = old + 3 * t;
        int ab = midpoint(map, m, v[0], v[1]);
        int bc = midpoint(map, m, v[1], v[2]);
        int ca = midpoint(map, m, v[2], v[0]);
        const int split[12] = {v[0], ab, ca, ab, v[1], bc, ca, bc, v[2], ab, bc, ca};
        memcpy(m->triangles + 12 * (size_t)t, split, sizeof split);
    }
    m->triangle_count = 4 * nt;
}

static int vertices_at(int level) { return (10 << (2 * level)) + 2; }
static int triangles_at(int level) { return 20 << (2 * level); }

/* The unit icosahedron in m, whose arrays have room for it. */
static void set_icosahedron(fbf_mesh *m)
{
    int i;
    for (i = 0; i < 12; i++) set_length(m->positions + 3 * i, icosahedron_vertices[i], 1.0);
    memcpy(m->triangles, icosahedron_faces, sizeof icosahedron_faces);
    m->vertex_count = 12;
    m->triangle_count = 20;
}

fbf_status fbf_mesh_icosphere(int subdivisions, double radius, const fbf_allocator *allocator,
                              fbf_mesh *out)
{
    fbf_allocator al;
    fbf_status st = check_args(radius, out);
    int level, i, *old = NULL;
    size_t old_ints = 0, slots = 1;
    edge_map map = {NULL, 0};
    if (st != FBF_OK) return st;
    if (subdivisions < 0 || subdivisions > MAX_SUBDIVISIONS) return FBF_E_INVALID_ARGUMENT;
    al = fbf__allocator_or_default(allocator);
    st = fbf__mesh_alloc(&al, vertices_at(subdivisions), triangles_at(subdivisions), out);
    if (st != FBF_OK) return st;
    if (subdivisions > 0) {
        /* The level before the last has the most triangles to copy and edges to split. */
        old_ints = 3 * (size_t)triangles_at(subdivisions - 1);
        while (slots < old_ints) slots *= 2; /* at least twice the edge count, 3/2 per triangle */
        old = fbf__calloc(&al, old_ints, sizeof(int));
        map.slots = fbf__calloc(&al, slots, sizeof(edge_slot));
        map.mask = slots - 1;
        if (!old || !map.slots) {
            fbf__free(&al, old);
            fbf__free(&al, map.slots);
            fbf_mesh_free(out);
            return FBF_E_NOMEM;
        }
    }
    set_icosahedron(out);
    for (level = 0; level < subdivisions; level++) {
        memcpy(old, out->triangles, 3 * (size_t)out->triangle_count * sizeof(int));
        subdivide(&map, old, out->triangle_count, out);
    }
    for (i = 0; i < 3 * out->vertex_count; i++) out->positions[i] *= radius;
    fbf__free(&al, old);
    fbf__free(&al, map.slots);
    return FBF_OK;
}
