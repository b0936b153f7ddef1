/* Checks a host mesh before a body is made of it: everything the method needs of a closed,
 * outward-oriented triangle surface. Messages name the 0-based vertex, triangle or edge. */
#include "common.h"
#include "validate.h"
#include "vec3.h"

#include <math.h>

#include <stdlib.h>

typedef struct edge {
    int lo, hi;   /* vertex numbers, lo < hi */
    int triangle; /* which triangle uses it */
    int forward;  /* 1 when that triangle runs lo -> hi */
} edge;


typedef struct point {
    double x, y, z;
    int vertex;
} point;

static int compare_edges(const void *a, const void *b)
{
    const edge *e = a, *f = b;
    if (e->lo != f->lo) return e->lo < f->lo ? -1 : 1;
    if (e->hi != f->hi) return e->hi < f->hi ? -1 : 1;
    return e->triangle < f->triangle ? -1 : e->triangle > f->triangle;
}

static int compare_triples(const void *a, const void *b)
{
    const fbf__triple *s = a, *t = b;
    int c;
    for (c = 0; c < 3; c++)
        if (s->v[c] != t->v[c]) return s->v[c] < t->v[c] ? -1 : 1;
    return s->triangle < t->triangle ? -1 : s->triangle > t->triangle;
}

static int compare_points(const void *a, const void *b)
{
    const point *p = a, *q = b;
    if (p->x != q->x) return p->x < q->x ? -1 : 1;
    if (p->y != q->y) return p->y < q->y ? -1 : 1;
    if (p->z != q->z) return p->z < q->z ? -1 : 1;
    return p->vertex < q->vertex ? -1 : p->vertex > q->vertex;
}

/* The extents whose arithmetic stays representable: squared areas go as extent^4 and volumes as
 * extent^3, so a much larger mesh would overflow and a much smaller one underflow (areas of 0,
 * inf or NaN, misreported as degenerate triangles). */
#define MESH_EXTENT_MIN 1e-50
#define MESH_EXTENT_MAX 1e50

/* The largest side of the bounding box of finite positions (0 without vertices). */
static double mesh_extent(const fbf__mesh_view *m)
{
    double extent = 0.0;
    int v, c;
    for (c = 0; c < 3 && m->vertex_count > 0; c++) {
        double lo = m->positions[c], hi = lo;
        for (v = 1; v < m->vertex_count; v++) {
            const double x = m->positions[3 * v + c];
            lo = x < lo ? x : lo;
            hi = x > hi ? x : hi;
        }
        extent = hi - lo > extent ? hi - lo : extent;
    }
    return extent;
}

static fbf_status check_vertices(const fbf__mesh_view *m, double extent, char *err,
                                 size_t size)
{
    int v, c;
    for (v = 0; v < m->vertex_count; v++)
        for (c = 0; c < 3; c++)
            if (!fbf__is_finite(m->positions[3 * v + c])) {
                fbf__message(err, size, "vertex %d: coordinate %d is not finite", v, c);
                return FBF_E_NOT_FINITE;
            }
    if (m->vertex_count > 0 && !(extent >= MESH_EXTENT_MIN && extent <= MESH_EXTENT_MAX)) {
        fbf__message(err, size, "mesh: extent %g is out of range %g .. %g (scale the mesh: its "
                     "areas and volume would not be representable)", extent, MESH_EXTENT_MIN,
                     MESH_EXTENT_MAX);
        return FBF_E_BAD_MESH;
    }
    return FBF_OK;
}

static double triangle_area2(const fbf__mesh_view *m, int t)
{
    const int *v = m->triangles + 3 * t;
    double n[3];
    fbf__triangle_normal(m->positions + 3 * v[0], m->positions + 3 * v[1], m->positions + 3 * v[2],
                         n);
    return fbf__vec3_dot(n, n);
}

static fbf_status check_triangles(const fbf__mesh_view *m, char *err, size_t size)
{
    int t, c;
    for (t = 0; t < m->triangle_count; t++) {
        const int *v = m->triangles + 3 * t;
        for (c = 0; c < 3; c++)
            if (v[c] < 0 || v[c] >= m->vertex_count) {
                fbf__message(err, size, "triangle %d: vertex index %d is out of range 0..%d", t,
                             v[c], m->vertex_count - 1);
                return FBF_E_BAD_MESH;
            }
        if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
            fbf__message(err, size, "triangle %d: repeats vertex (%d %d %d)", t, v[0], v[1], v[2]);
            return FBF_E_BAD_MESH;
        }
        if (!(triangle_area2(m, t) > 0.0)) {
            fbf__message(err, size, "triangle %d: zero area", t);
            return FBF_E_BAD_MESH;
        }
    }
    return FBF_OK;
}

static void sort3(int v[3])
{
    int t;
    if (v[0] > v[1]) { t = v[0]; v[0] = v[1]; v[1] = t; }
    if (v[1] > v[2]) { t = v[1]; v[1] = v[2]; v[2] = t; }
    if (v[0] > v[1]) { t = v[0]; v[0] = v[1]; v[1] = t; }
}

fbf_status fbf__sorted_triples(const int *tri, int triangle_count, const unsigned char *skip,
                               const fbf_allocator *a, fbf__triple **out, int *count)
{
    fbf__triple *t = fbf__calloc(a, (size_t)triangle_count, sizeof *t);
    int k, c, n = 0;
    *out = t, *count = 0;
    if (!t && triangle_count > 0) return FBF_E_NOMEM;
    for (k = 0; k < triangle_count; k++) {
        if (skip && skip[k]) continue;
        for (c = 0; c < 3; c++) t[n].v[c] = tri[3 * (size_t)k + c];
        sort3(t[n].v);
        t[n++].triangle = k;
    }
    qsort(t, (size_t)n, sizeof *t, compare_triples);
    *count = n;
    return FBF_OK;
}

static fbf_status check_repeated_triangles(const fbf__mesh_view *m, const fbf_allocator *a,
                                           char *err, size_t size)
{
    fbf__triple *t;
    int k, n;
    fbf_status st = fbf__sorted_triples(m->triangles, m->triangle_count, NULL, a, &t, &n);
    if (st != FBF_OK) return st;
    for (k = 1; k < n && st == FBF_OK; k++)
        if (t[k].v[0] == t[k - 1].v[0] && t[k].v[1] == t[k - 1].v[1] &&
            t[k].v[2] == t[k - 1].v[2]) {
            fbf__message(err, size, "triangles %d and %d: the same three vertices",
                         t[k - 1].triangle, t[k].triangle);
            st = FBF_E_BAD_MESH;
        }
    fbf__free(a, t);
    return st;
}

static fbf_status check_edge_run(const edge *e, int count, char *err, size_t size)
{
    if (count != 2) {
        fbf__message(err, size,
                     "edge %d-%d: used by %d triangle%s (a closed surface uses each edge twice)",
                     e->lo, e->hi, count, count == 1 ? "" : "s");
        return FBF_E_BAD_MESH;
    }
    if (e[0].forward == e[1].forward) {
        fbf__message(err, size,
                     "edge %d-%d: triangles %d and %d run it the same way (inconsistent "
                     "orientation)", e->lo, e->hi, e[0].triangle, e[1].triangle);
        return FBF_E_BAD_MESH;
    }
    return FBF_OK;
}

static fbf_status check_edges(const fbf__mesh_view *m, const fbf_allocator *a, char *err,
                              size_t size)
{
    const int count = 3 * m->triangle_count;
    edge *e = fbf__calloc(a, (size_t)count, sizeof *e);
    fbf_status st = FBF_OK;
    int k, start;
    if (!e) return FBF_E_NOMEM;
    for (k = 0; k < count; k++) {
        int from = m->triangles[k], to = m->triangles[k % 3 == 2 ? k - 2 : k + 1];
        e[k].lo = from < to ? from : to;
        e[k].hi = from < to ? to : from;
        e[k].forward = from < to;
        e[k].triangle = k / 3;
    }
    qsort(e, (size_t)count, sizeof *e, compare_edges);
    for (start = 0; start < count && st == FBF_OK;) {
        int end = start + 1;
        while (end < count && e[end].lo == e[start].lo && e[end].hi == e[start].hi) end++;
        st = check_edge_run(e + start, end - start, err, size);
        start = end;
    }
    fbf__free(a, e);
    return st;
}

/* Two vertices closer than NEAR x the extent (in every coordinate) make the fibers between them
 * so stiff that the system is numerically singular. p is sorted by x, so only the run of points
 * within that distance in x is compared with each one. */
#define NEAR 1e-10

static fbf_status check_distinct(const point *p, int count, double extent, char *err,
                                 size_t size)
{
    const double tol = NEAR * extent;
    int k, j;
    for (k = 0; k < count; k++)
        for (j = k + 1; j < count && p[j].x - p[k].x <= tol; j++) {
            if (fabs(p[j].y - p[k].y) > tol || fabs(p[j].z - p[k].z) > tol) continue;
            if (p[j].x == p[k].x && p[j].y == p[k].y && p[j].z == p[k].z)
                fbf__message(err, size, "vertices %d and %d: at the same position", p[k].vertex,
                             p[j].vertex);
            else
                fbf__message(err, size, "vertices %d and %d: closer than %g of the mesh's extent "
                             "(merge them)", p[k].vertex, p[j].vertex, NEAR);
            return FBF_E_BAD_MESH;
        }
    return FBF_OK;
}

static fbf_status check_used_and_distinct(const fbf__mesh_view *m, double extent,
                                          const fbf_allocator *a, char *err, size_t size)
{
    point *p = fbf__calloc(a, (size_t)m->vertex_count, sizeof *p);
    int *used = fbf__calloc(a, (size_t)m->vertex_count, sizeof *used);
    fbf_status st = FBF_OK;
    int k;
    if (!p || !used) {
        fbf__free(a, p);
        fbf__free(a, used);
        return FBF_E_NOMEM;
    }
    for (k = 0; k < 3 * m->triangle_count; k++) used[m->triangles[k]] = 1;
    for (k = 0; k < m->vertex_count && st == FBF_OK; k++)
        if (!used[k]) {
            fbf__message(err, size, "vertex %d: no triangle uses it", k);
            st = FBF_E_BAD_MESH;
        }
    for (k = 0; k < m->vertex_count; k++) {
        p[k].x = m->positions[3 * k];
        p[k].y = m->positions[3 * k + 1];
        p[k].z = m->positions[3 * k + 2];
        p[k].vertex = k;
    }
    qsort(p, (size_t)m->vertex_count, sizeof *p, compare_points);
    if (st == FBF_OK) st = check_distinct(p, m->vertex_count, extent, err, size);
    fbf__free(a, p);
    fbf__free(a, used);
    return st;
}

static void surface_vertex(const fbf__surface *s, int i, double out[3])
{
    int d;
    for (d = 0; d < 3; d++) out[d] = s->coord[d][(size_t)i * (size_t)s->vertex_stride];
}

double fbf__surface_volume(const fbf__surface *s, int origin)
{
    double o[3], v = 0.0;
    int t;
    if (s->triangle_count < 1) return 0.0;
    surface_vertex(s, origin, o);
    for (t = 0; t < s->triangle_count; t++) {
        const size_t at = (size_t)t * (size_t)s->triangle_stride;
        double a[3], b[3], c[3], area[3], r[3];
        surface_vertex(s, s->corner[0][at], a);
        surface_vertex(s, s->corner[1][at], b);
        surface_vertex(s, s->corner[2][at], c);
        fbf__triangle_area_vector(a, b, c, area); /* as fbf__face_areas */
        fbf__vec3_sub(a, o, r);
        v += fbf__vec3_dot(r, area);
    }
    return v / 3.0;
}

/* The host mesh's enclosed volume, from its vertex 0. */
static double volume(const fbf__mesh_view *m)
{
    fbf__surface s;
    int d;
    for (d = 0; d < 3; d++) {
        s.coord[d] = m->positions + d;
        s.corner[d] = m->triangles + d;
    }
    s.vertex_stride = 3;
    s.triangle_stride = 3;
    s.triangle_count = m->triangle_count;
    return fbf__surface_volume(&s, 0);
}

fbf_status fbf__validate_mesh(const fbf__mesh_view *m, const fbf_allocator *a, char *err,
                              size_t size)
{
    const double extent = mesh_extent(m); /* used once the positions are known finite */
    fbf_status st;
    double v;
    if ((st = check_vertices(m, extent, err, size)) != FBF_OK) return st;
    if ((st = check_triangles(m, err, size)) != FBF_OK) return st;
    if ((st = check_repeated_triangles(m, a, err, size)) != FBF_OK) return st;
    if ((st = check_edges(m, a, err, size)) != FBF_OK) return st;
    if ((st = check_used_and_distinct(m, extent, a, err, size)) != FBF_OK) return st;
    if (!((v = volume(m)) > 0.0)) {
        fbf__message(err, size, "mesh: enclosed volume %g is not positive (triangles must run "
                     "counter-clockwise seen from outside)", v);
        return FBF_E_BAD_MESH;
    }
    return FBF_OK;
}
