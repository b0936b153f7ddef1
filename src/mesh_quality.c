/* Mesh quality (fbf_mesh_quality_sized): slivers, creases and fold-backs, the warnings of a mesh
 * fbf_mesh_check accepts.
 *
 * The sound triangles are fbf_mesh_check's (fbf__mesh_sound_triangles); each one's radius ratio
 * and unit normal are computed on coordinates divided by the bounding box diagonal (no overflow
 * or underflow of the fourth powers), the edges come from the sorted edge uses, and the angle
 * between two unit normals is atan2(|n1 x n2|, n1 . n2), accurate near 0 and near 180 degrees.
 * O(F log F + N). */
#include "mesh_check.h"

#include "common.h"
#include "vec3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEGREES (180.0 / 3.14159265358979323846)

/* The scratch of one call, freed together. */
typedef struct quality_work {
    const fbf__mesh_view *m;
    const fbf_allocator *a;
    unsigned char *sound; /* triangle_count: 0 for a sound triangle */
    double *normal;       /* 3 * triangle_count: unit normals of the sound triangles */
    double *area;         /* triangle_count: the sound triangles' areas, in the order measured */
    double diag;
} quality_work;

static void reset(fbf_mesh_quality_report *q)
{
    memset(q, 0, sizeof *q);
    q->worst_triangle = -1;
    q->worst_radius_ratio = 1.0;
    q->worst_edge[0] = q->worst_edge[1] = -1;
    q->worst_edge_triangles[0] = q->worst_edge_triangles[1] = -1;
}

/* Triangle t's radius ratio 4 |n|^2 / ((a + b + c) a b c), n = (b - a) x (c - a), and its unit
 * normal into normal, on the coordinates divided by diag; *area its area in file units. */
static double radius_ratio(const fbf__mesh_view *m, int t, double diag, double normal[3],
                           double *area)
{
    const int *v = m->triangles + 3 * (size_t)t;
    double p[3][3], e[3][3], len[3], n2;
    int c, d;
    for (c = 0; c < 3; c++)
        for (d = 0; d < 3; d++) p[c][d] = m->positions[3 * (size_t)v[c] + d] / diag;
    for (c = 0; c < 3; c++) {
        fbf__vec3_sub(p[(c + 1) % 3], p[c], e[c]);
        len[c] = fbf__vec3_norm(e[c]);
    }
    fbf__triangle_normal(p[0], p[1], p[2], normal);
    n2 = fbf__vec3_dot(normal, normal);
    *area = 0.5 * sqrt(n2) * diag * diag;
    fbf__vec3_normalise(normal);
    return 4.0 * n2 / ((len[0] + len[1] + len[2]) * len[0] * len[1] * len[2]);
}

static int compare_doubles(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The slivers, the worst triangle and the median area. */
static void measure_triangles(quality_work *w, fbf_mesh_quality_report *q)
{
    int t, n = 0;
    for (t = 0; t < w->m->triangle_count; t++) {
        double area, rho;
        if (w->sound[t]) continue;
        rho = radius_ratio(w->m, t, w->diag, w->normal + 3 * (size_t)t, &area);
        w->area[n++] = area;
        if (rho < FBF_SLIVER_RADIUS_RATIO) q->slivers++;
        if (q->worst_triangle < 0 || rho < q->worst_radius_ratio) {
            q->worst_triangle = t;
            q->worst_radius_ratio = rho;
            q->worst_triangle_area = area;
        }
    }
    q->measured_triangles = n;
    if (n == 0) return;
    qsort(w->area, (size_t)n, sizeof *w->area, compare_doubles);
    q->median_area = n % 2 ? w->area[n / 2] : 0.5 * (w->area[n / 2 - 1] + w->area[n / 2]);
}

/* The angle in degrees between the unit normals of triangles s and t. */
static double normal_angle(const quality_work *w, int s, int t)
{
    const double *a = w->normal + 3 * (size_t)s, *b = w->normal + 3 * (size_t)t;
    double x[3];
    fbf__vec3_cross(a, b, x);
    return atan2(fbf__vec3_norm(x), fbf__vec3_dot(a, b)) * DEGREES;
}

/* The creases, the fold-backs and the worst edge. */
static fbf_status measure_edges(quality_work *w, fbf_mesh_quality_report *q)
{
    fbf__edge_use *e = NULL;
    int n = 0, start, end;
    fbf_status st = fbf__sorted_edge_uses(w->m->triangles, w->m->triangle_count, w->sound, w->a,
                                          &e, &n);
    if (st != FBF_OK) return st;
    for (start = 0; start < n; start = end) {
        const fbf__edge_use *u = e + start;
        double angle;
        end = fbf__edge_run_end(e, n, start);
        if (end - start != 2 || u[0].forward == u[1].forward) continue;
        angle = normal_angle(w, u[0].tri, u[1].tri);
        q->measured_edges++;
        if (angle > FBF_CREASE_ANGLE) q->creases++;
        if (angle > FBF_FOLD_BACK_ANGLE) q->fold_backs++;
        if (q->worst_edge[0] < 0 || angle > q->worst_edge_angle) {
            q->worst_edge[0] = u[0].lo;
            q->worst_edge[1] = u[0].hi;
            q->worst_edge_triangles[0] = u[0].tri; /* sorted by triangle within the edge */
            q->worst_edge_triangles[1] = u[1].tri;
            q->worst_edge_angle = angle;
        }
    }
    fbf__free(w->a, e);
    return FBF_OK;
}

/* The warnings as a sentence. */
static void describe(fbf_mesh_quality_report *q)
{
    char slivers[128] = "", folds[64] = "", creases[192] = "";
    if (q->slivers)
        fbf__message(slivers, sizeof slivers, "%d sliver triangle%s (radius ratio below %g; the "
                     "worst, triangle %d: %.3g)", q->slivers, q->slivers == 1 ? "" : "s",
                     FBF_SLIVER_RADIUS_RATIO, q->worst_triangle, q->worst_radius_ratio);
    if (q->fold_backs)
        fbf__message(folds, sizeof folds, "; %d fold-back%s, more than %g", q->fold_backs,
                     q->fold_backs == 1 ? "" : "s", FBF_FOLD_BACK_ANGLE);
    if (q->creases)
        fbf__message(creases, sizeof creases, "%d crease edge%s (normals more than %g degrees "
                     "apart%s; the worst, edge %d-%d of triangles %d and %d: %.1f degrees)",
                     q->creases, q->creases == 1 ? "" : "s", FBF_CREASE_ANGLE, folds,
                     q->worst_edge[0], q->worst_edge[1], q->worst_edge_triangles[0],
                     q->worst_edge_triangles[1], q->worst_edge_angle);
    fbf__message(q->message, sizeof q->message, "%s%s%s", slivers,
                 slivers[0] && creases[0] ? "; " : "", creases);
}

static fbf_status quality(const fbf_mesh *mesh, fbf_mesh_quality_report *q)
{
    fbf__mesh_view m;
    fbf_allocator a;
    quality_work w;
    fbf_status st;
    size_t nt;
    reset(q);
    st = fbf__mesh_arguments("fbf_mesh_quality", mesh, 0.0, q->message, sizeof q->message);
    if (st != FBF_OK) return st;
    m = fbf__mesh_view_of(mesh);
    a = fbf__allocator_or_default(&mesh->allocator);
    nt = (size_t)m.triangle_count;
    memset(&w, 0, sizeof w);
    w.m = &m;
    w.a = &a;
    w.sound = fbf__calloc(&a, nt, 1);
    w.normal = fbf__calloc(&a, 3 * nt, sizeof *w.normal);
    w.area = fbf__calloc(&a, nt, sizeof *w.area);
    st = w.sound && w.normal && w.area ? FBF_OK : FBF_E_NOMEM;
    if (st == FBF_OK) st = fbf__mesh_sound_triangles(&m, &a, w.sound, &w.diag);
    if (st == FBF_OK) measure_triangles(&w, q);
    if (st == FBF_OK) st = measure_edges(&w, q);
    fbf__free(&a, w.sound);
    fbf__free(&a, w.normal);
    fbf__free(&a, w.area);
    if (st == FBF_OK) {
        describe(q);
    } else {
        reset(q);
        fbf__message(q->message, sizeof q->message, "fbf_mesh_quality: out of memory");
    }
    return st;
}

fbf_status fbf_mesh_quality_sized(const fbf_mesh *mesh, fbf_mesh_quality_report *out,
                                  size_t size)
{
    fbf_mesh_quality_report q;
    fbf_status st;
    if (!out || size == 0) return FBF_E_INVALID_ARGUMENT;
    st = quality(mesh, &q);
    if (size > sizeof q) memset((char *)out + sizeof q, 0, size - sizeof q);
    memcpy(out, &q, size < sizeof q ? size : sizeof q);
    return st;
}
