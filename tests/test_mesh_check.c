/* fbf_mesh_check and fbf_mesh_repair (issue 14): every problem counted, checked against a brute-
 * force count written independently here (O(N^2 + F^2) loops over the definitions); repairs of
 * liver.obj and of synthetic problems; bad arguments; failed allocations. */
#include "fiberfluid.h"
#include "helpers.h"
#include "suites.h"

#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- meshes the tests own (malloc, the mesh's allocator left unset) -------------------------- */

/* A copy of src with room for extra_v more vertices and extra_t more triangles (counts as src). */
static fbf_mesh copy_mesh(const fbf_mesh *src, int extra_v, int extra_t)
{
    fbf_mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = src->vertex_count;
    m.triangle_count = src->triangle_count;
    m.positions = calloc(3 * (size_t)(src->vertex_count + extra_v) + 1, sizeof(double));
    m.triangles = calloc(3 * (size_t)(src->triangle_count + extra_t) + 1, sizeof(int));
    ck_assert_ptr_nonnull(m.positions);
    ck_assert_ptr_nonnull(m.triangles);
    memcpy(m.positions, src->positions, 3 * (size_t)src->vertex_count * sizeof(double));
    memcpy(m.triangles, src->triangles, 3 * (size_t)src->triangle_count * sizeof(int));
    return m;
}

static fbf_mesh sphere(int subdivisions, int extra_v, int extra_t)
{
    fbf_mesh g, m;
    ck_assert_int_eq(fbf_mesh_icosphere(subdivisions, 1.0, NULL, &g), FBF_OK);
    m = copy_mesh(&g, extra_v, extra_t);
    fbf_mesh_free(&g);
    return m;
}

static void flip(fbf_mesh *m, int t)
{
    int *v = m->triangles + 3 * t, k = v[1];
    v[1] = v[2];
    v[2] = k;
}

static int add_vertex(fbf_mesh *m, double x, double y, double z)
{
    double *p = m->positions + 3 * m->vertex_count;
    p[0] = x, p[1] = y, p[2] = z;
    return m->vertex_count++;
}

static int add_triangle(fbf_mesh *m, int a, int b, int c)
{
    int *v = m->triangles + 3 * m->triangle_count;
    v[0] = a, v[1] = b, v[2] = c;
    return m->triangle_count++;
}

/* A triangle other than t using edge a-b (either way), -1 for none. */
static int other_triangle(const fbf_mesh *m, int t, int a, int b)
{
    int u, c;
    for (u = 0; u < m->triangle_count; u++)
        for (c = 0; c < 3 && u != t; c++) {
            const int p = m->triangles[3 * u + c], q = m->triangles[3 * u + (c + 1) % 3];
            if ((p == a && q == b) || (p == b && q == a)) return u;
        }
    return -1;
}

/* ---- the brute-force reference --------------------------------------------------------------- */

typedef struct ref {
    int nonfinite, bad, repeated, degenerate, duplicate, unused, coincident;
    int boundary, nonmanifold, misoriented, components;
} ref;

static int finite3(const double *p) { return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]); }

static const double *at(const fbf_mesh *m, int v) { return m->positions + 3 * v; }

/* 0: fine, 1: an index out of range, 2: a vertex twice. */
static int triangle_state(const fbf_mesh *m, int t)
{
    const int *v = m->triangles + 3 * t;
    int c;
    for (c = 0; c < 3; c++)
        if (v[c] < 0 || v[c] >= m->vertex_count) return 1;
    return v[0] == v[1] || v[1] == v[2] || v[0] == v[2] ? 2 : 0;
}

static int same_set(const int *a, const int *b)
{
    int c, d, hits = 0;
    for (c = 0; c < 3; c++)
        for (d = 0; d < 3; d++) hits += a[c] == b[d];
    return hits == 3;
}

/* Triangles the edge analysis uses: fine, and not the vertex set of an earlier fine one. */
static int *edge_set(const fbf_mesh *m, ref *r)
{
    int *in = calloc((size_t)m->triangle_count + 1, sizeof *in), t, u;
    ck_assert_ptr_nonnull(in);
    for (t = 0; t < m->triangle_count; t++) {
        const int s = triangle_state(m, t);
        r->bad += s == 1;
        r->repeated += s == 2;
        if (s != 0) continue;
        in[t] = 1;
        for (u = 0; u < t && in[t]; u++)
            if (triangle_state(m, u) == 0 && same_set(m->triangles + 3 * t, m->triangles + 3 * u)) {
                in[t] = 0;
                r->duplicate++;
            }
    }
    return in;
}

static double diagonal(const fbf_mesh *m)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY}, s = 0;
    int v, c;
    for (v = 0; v < m->vertex_count; v++)
        if (finite3(at(m, v)))
            for (c = 0; c < 3; c++) {
                lo[c] = fmin(lo[c], at(m, v)[c]);
                hi[c] = fmax(hi[c], at(m, v)[c]);
            }
    for (c = 0; c < 3; c++) s += hi[c] > lo[c] ? (hi[c] - lo[c]) * (hi[c] - lo[c]) : 0;
    return sqrt(s);
}

static void count_degenerate(const fbf_mesh *m, ref *r)
{
    const double d = diagonal(m);
    int t, c;
    for (t = 0; t < m->triangle_count; t++) {
        const int *v = m->triangles + 3 * t;
        double e[2][3], n[3];
        if (triangle_state(m, t) != 0 || !finite3(at(m, v[0])) || !finite3(at(m, v[1])) ||
            !finite3(at(m, v[2])))
            continue;
        for (c = 0; c < 3; c++) {
            e[0][c] = at(m, v[1])[c] - at(m, v[0])[c];
            e[1][c] = at(m, v[2])[c] - at(m, v[0])[c];
        }
        n[0] = e[0][1] * e[1][2] - e[0][2] * e[1][1];
        n[1] = e[0][2] * e[1][0] - e[0][0] * e[1][2];
        n[2] = e[0][0] * e[1][1] - e[0][1] * e[1][0];
        r->degenerate += !(0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) > 1e-12 * d * d);
    }
}

static int root(int *p, int i)
{
    while (p[i] != i) i = p[i];
    return i;
}

static void unite(int *p, int i, int j)
{
    i = root(p, i);
    j = root(p, j);
    if (i != j) p[i > j ? i : j] = i < j ? i : j;
}

static void count_vertices(const fbf_mesh *m, double tol, ref *r)
{
    int *used = calloc((size_t)m->vertex_count + 1, sizeof *used);
    int *p = calloc((size_t)m->vertex_count + 1, sizeof *p), v, w, k;
    ck_assert(used && p);
    for (k = 0; k < 3 * m->triangle_count; k++)
        if (m->triangles[k] >= 0 && m->triangles[k] < m->vertex_count) used[m->triangles[k]] = 1;
    for (v = 0; v < m->vertex_count; v++) {
        p[v] = v;
        r->nonfinite += !finite3(at(m, v));
        r->unused += !used[v];
    }
    for (v = 0; v < m->vertex_count; v++)
        for (w = 0; w < v; w++) {
            double d2 = 0;
            int c;
            if (!used[v] || !used[w] || !finite3(at(m, v)) || !finite3(at(m, w))) continue;
            for (c = 0; c < 3; c++) d2 += (at(m, v)[c] - at(m, w)[c]) * (at(m, v)[c] - at(m, w)[c]);
            if (sqrt(d2) <= tol) unite(p, v, w);
        }
    for (v = 0; v < m->vertex_count; v++) r->coincident += root(p, v) != v;
    free(used);
    free(p);
}

/* Uses of edge a-b by the triangles in the set: how many, how many run a -> b, and joins them. */
static int edge_uses(const fbf_mesh *m, const int *in, int a, int b, int *forward, int *p,
                     int first)
{
    int u, c, n = 0;
    *forward = 0;
    for (u = 0; u < m->triangle_count; u++)
        for (c = 0; c < 3 && in[u]; c++) {
            const int x = m->triangles[3 * u + c], y = m->triangles[3 * u + (c + 1) % 3];
            if ((x == a && y == b) || (x == b && y == a)) {
                n++;
                *forward += x == a;
                unite(p, first, u);
            }
        }
    return n;
}

/* 1 when corner c of triangle t is the first use of its edge (lowest triangle, then corner). */
static int first_use(const fbf_mesh *m, const int *in, int t, int c)
{
    const int a = m->triangles[3 * t + c], b = m->triangles[3 * t + (c + 1) % 3];
    int u, d;
    for (u = 0; u <= t; u++)
        for (d = 0; d < 3 && in[u] && (u < t || d < c); d++) {
            const int x = m->triangles[3 * u + d], y = m->triangles[3 * u + (d + 1) % 3];
            if ((x == a && y == b) || (x == b && y == a)) return 0;
        }
    return 1;
}

static void count_edges(const fbf_mesh *m, const int *in, ref *r)
{
    int *p = calloc((size_t)m->triangle_count + 1, sizeof *p), t, c;
    ck_assert_ptr_nonnull(p);
    for (t = 0; t < m->triangle_count; t++) p[t] = t;
    for (t = 0; t < m->triangle_count; t++)
        for (c = 0; c < 3 && in[t]; c++) {
            int forward, n;
            if (!first_use(m, in, t, c)) continue;
            n = edge_uses(m, in, m->triangles[3 * t + c], m->triangles[3 * t + (c + 1) % 3],
                          &forward, p, t);
            r->boundary += n == 1;
            r->nonmanifold += n > 2;
            r->misoriented += n == 2 && forward != 1;
        }
    for (t = 0; t < m->triangle_count; t++) r->components += in[t] && root(p, t) == t;
    free(p);
}

static ref reference(const fbf_mesh *m, double tol)
{
    ref r;
    int *in;
    memset(&r, 0, sizeof r);
    in = edge_set(m, &r);
    count_degenerate(m, &r);
    count_vertices(m, tol, &r);
    count_edges(m, in, &r);
    free(in);
    return r;
}

/* The library's report agrees with the reference on every count. */
static void assert_agrees(const fbf_mesh_report *got, const ref *want)
{
    ck_assert_int_eq(got->nonfinite_vertices, want->nonfinite);
    ck_assert_int_eq(got->bad_indices, want->bad);
    ck_assert_int_eq(got->repeated_vertex_triangles, want->repeated);
    ck_assert_int_eq(got->degenerate_triangles, want->degenerate);
    ck_assert_int_eq(got->duplicate_triangles, want->duplicate);
    ck_assert_int_eq(got->unused_vertices, want->unused);
    ck_assert_int_eq(got->coincident_vertices, want->coincident);
    ck_assert_int_eq(got->boundary_edges, want->boundary);
    ck_assert_int_eq(got->nonmanifold_edges, want->nonmanifold);
    ck_assert_int_eq(got->misoriented_edges, want->misoriented);
    ck_assert_int_eq(got->components, want->components);
}

/* Checks m, asserts the reference agrees, returns the status. */
static fbf_status check(const fbf_mesh *m, double tol, fbf_mesh_report *r)
{
    const fbf_status st = fbf_mesh_check(m, tol, r);
    ref want = reference(m, tol);
    ck_assert_int_eq(r->vertex_count, m->vertex_count);
    ck_assert_int_eq(r->triangle_count, m->triangle_count);
    assert_agrees(r, &want);
    ck_assert(st == FBF_OK || st == FBF_E_BAD_MESH);
    ck_assert_int_eq(st == FBF_OK, r->message[0] == '\0');
    return st;
}

/* All counts but components zero. */
static int nothing_counted(const fbf_mesh_report *r)
{
    return !r->nonfinite_vertices && !r->bad_indices && !r->repeated_vertex_triangles &&
           !r->degenerate_triangles && !r->duplicate_triangles && !r->unused_vertices &&
           !r->coincident_vertices && !r->boundary_edges && !r->nonmanifold_edges &&
           !r->misoriented_edges;
}

static int meshes_equal(const fbf_mesh *a, const fbf_mesh *b)
{
    return a->vertex_count == b->vertex_count && a->triangle_count == b->triangle_count &&
           memcmp(a->positions, b->positions, 3 * (size_t)a->vertex_count * sizeof(double)) == 0 &&
           memcmp(a->triangles, b->triangles, 3 * (size_t)a->triangle_count * sizeof(int)) == 0;
}

/* Repairs m, checks the result against the reference too, returns the status. */
static fbf_status repair(const fbf_mesh *m, double tol, fbf_mesh *out, fbf_mesh_report *after)
{
    fbf_mesh_report again;
    const fbf_status st = fbf_mesh_repair(m, tol, NULL, out, after);
    ck_assert(st == FBF_OK || st == FBF_E_BAD_MESH);
    ck_assert_int_eq(check(out, tol, &again), st);
    ck_assert_int_eq(memcmp(&again, after, sizeof again), 0);
    return st;
}

/* The signed volume of triangles [t0, t1), plainly. */
static double volume_of(const fbf_mesh *m, int t0, int t1)
{
    double v = 0;
    int t;
    for (t = t0; t < t1; t++) {
        const double *a = at(m, m->triangles[3 * t]), *b = at(m, m->triangles[3 * t + 1]),
                     *c = at(m, m->triangles[3 * t + 2]);
        v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
             a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    return v / 6.0;
}

static int body_accepts(const fbf_mesh *m)
{
    fbf_body_def def = test_def_for_mesh(m);
    fbf_body *b = NULL;
    const fbf_status st = fbf_body_create(&def, &b);
    fbf_body_destroy(b);
    return st == FBF_OK;
}

/* ---- liver.obj ------------------------------------------------------------------------------- */

START_TEST(test_liver_check)
{
    fbf_mesh m = test_load_mesh("liver.obj");
    fbf_mesh_report r;
    ck_assert_int_eq(m.vertex_count, 181); /* the loader keeps the unused vertices */
    ck_assert_int_eq(m.triangle_count, 274);
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.unused_vertices, 42);
    r.unused_vertices = 0;
    ck_assert(nothing_counted(&r));
    ck_assert_int_eq(r.components, 1);
    ck_assert_int_eq(r.first_problem_vertex, 139); /* 1-based 140..181 in the file */
    ck_assert_int_eq(r.first_problem_triangle, -1);
    ck_assert_double_eq_tol(r.volume, 36.57, 0.01);           /* meshes/README.md */
    ck_assert_double_eq_tol(r.volume, volume_of(&m, 0, m.triangle_count), 1e-12 * r.volume);
    ck_assert_ptr_nonnull(strstr(r.message, "42 unused vertices"));
    /* The merge tolerance of a hundredth of the size finds no more: the mesh has no close pair. */
    ck_assert_int_eq(check(&m, 0.01, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.coincident_vertices, 0);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_liver_repair)
{
    fbf_mesh m = test_load_mesh("liver.obj"), out;
    fbf_mesh_report before, after;
    fbf_body_def def;
    fbf_body *b = NULL;
    int t, c;
    ck_assert_int_eq(fbf_mesh_check(&m, 0.0, &before), FBF_E_BAD_MESH);
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_OK);
    ck_assert_int_eq(out.vertex_count, m.vertex_count - 42);
    ck_assert_int_eq(out.triangle_count, m.triangle_count);
    ck_assert(nothing_counted(&after));
    ck_assert_str_eq(after.message, "");
    /* The same triangles, mapped: each corner at the position of the original's. */
    for (t = 0; t < m.triangle_count; t++)
        for (c = 0; c < 3; c++)
            ck_assert_int_eq(memcmp(at(&out, out.triangles[3 * t + c]),
                                    at(&m, m.triangles[3 * t + c]), 3 * sizeof(double)), 0);
    def = test_def_for_mesh(&out);
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_double_eq_tol(fbf_body_volume(b), before.volume, 1e-12 * before.volume);
    ck_assert_double_eq_tol(after.volume, before.volume, 1e-12 * before.volume);
    fbf_body_destroy(b);
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
}
END_TEST

/* The public meshes the README calls closed and consistent pass. */
START_TEST(test_public_meshes)
{
    static const char *const meshes[] = {"liver2.obj", "liver-smooth.obj", "malleus.obj",
                                         "ball.obj", "spot.obj", "fandisk.obj"};
    size_t k;
    for (k = 0; k < sizeof meshes / sizeof meshes[0]; k++) {
        fbf_mesh m = test_load_mesh(meshes[k]);
        fbf_mesh_report r;
        const fbf_status st = fbf_mesh_check(&m, 0.0, &r);
        ck_assert_msg(st == FBF_OK, "%s: %s", meshes[k], r.message);
        ck_assert_int_eq(r.components, 1);
        ck_assert(r.volume > 0);
        fbf_mesh_free(&m);
    }
}
END_TEST

START_TEST(test_bunny_and_cow)
{
    fbf_mesh bunny = test_load_mesh("stanford-bunny.obj"), cow = test_load_mesh("cow.obj"), out;
    fbf_mesh_report r;
    ck_assert_int_eq(fbf_mesh_check(&bunny, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.boundary_edges, 223); /* meshes/README.md */
    ck_assert_int_eq(r.unused_vertices, 1113);
    ck_assert_int_eq(r.misoriented_edges, 0);
    ck_assert_int_eq(r.nonmanifold_edges, 0);
    ck_assert_int_eq(fbf_mesh_repair(&bunny, 0.0, NULL, &out, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(out.vertex_count, 35947 - 1113);
    ck_assert_int_eq(r.boundary_edges, 223); /* holes are not filled */
    ck_assert_int_eq(r.unused_vertices, 0);
    fbf_mesh_free(&out);
    /* cow.obj: closed and consistent; its non-manifold vertex is not an edge problem. */
    ck_assert_int_eq(fbf_mesh_check(&cow, 0.0, &r), FBF_OK);
    ck_assert_double_eq_tol(r.volume, 53.57, 0.01);
    fbf_mesh_free(&bunny);
    fbf_mesh_free(&cow);
}
END_TEST

/* ---- synthetic problems ---------------------------------------------------------------------- */

START_TEST(test_clean_sphere)
{
    fbf_mesh m = sphere(2, 0, 0), out;
    fbf_mesh_report r, after;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_OK);
    ck_assert(nothing_counted(&r));
    ck_assert_int_eq(r.components, 1);
    ck_assert_int_eq(r.first_problem_triangle, -1);
    ck_assert_int_eq(r.first_problem_vertex, -1);
    ck_assert_double_eq_tol(r.volume, volume_of(&m, 0, m.triangle_count), 1e-13);
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_OK);
    ck_assert(meshes_equal(&m, &out)); /* nothing to repair: the same mesh */
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_flipped_triangle)
{
    fbf_mesh m = sphere(2, 0, 0), orig = sphere(2, 0, 0), out;
    fbf_mesh_report r, after;
    const int *v = m.triangles + 3 * 17;
    int first = 17, c;
    flip(&m, 17);
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.misoriented_edges, 3);
    r.misoriented_edges = 0;
    ck_assert(nothing_counted(&r));
    for (c = 0; c < 3; c++) {
        const int u = other_triangle(&m, 17, v[c], v[(c + 1) % 3]);
        first = u < first ? u : first;
    }
    ck_assert_int_eq(r.first_problem_triangle, first);
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_OK);
    ck_assert(meshes_equal(&out, &orig));
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
    fbf_mesh_free(&orig);
}
END_TEST

START_TEST(test_all_flipped)
{
    fbf_mesh m = sphere(2, 0, 0), orig = sphere(2, 0, 0), out;
    fbf_mesh_report r, after;
    int t;
    for (t = 0; t < m.triangle_count; t++) flip(&m, t);
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH); /* fbf_body_create refuses it */
    ck_assert(nothing_counted(&r));
    ck_assert(r.volume < 0);
    ck_assert_ptr_nonnull(strstr(r.message, "volume"));
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_OK);
    ck_assert(after.volume > 0);
    ck_assert_double_eq_tol(after.volume, -r.volume, 1e-13);
    ck_assert(meshes_equal(&out, &orig));
    ck_assert(body_accepts(&out));
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
    fbf_mesh_free(&orig);
}
END_TEST

START_TEST(test_removed_triangle)
{
    fbf_mesh m = sphere(2, 0, 0), out;
    fbf_mesh_report r, after;
    const int last = m.triangle_count - 1;
    memcpy(m.triangles + 3 * 40, m.triangles + 3 * last, 3 * sizeof(int)); /* 40 gone */
    m.triangle_count--;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.boundary_edges, 3);
    r.boundary_edges = 0;
    ck_assert(nothing_counted(&r));
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_E_BAD_MESH);
    ck_assert_int_eq(after.boundary_edges, 3); /* left: holes are not filled */
    ck_assert(meshes_equal(&out, &m));
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
}
END_TEST

/* Triangle 0's corner 0 moves to a copy of its vertex (at offset from it). */
static fbf_mesh split_vertex(double offset)
{
    fbf_mesh m = sphere(2, 1, 0);
    const int v = m.triangles[0];
    m.triangles[0] = add_vertex(&m, at(&m, v)[0] + offset, at(&m, v)[1], at(&m, v)[2]);
    return m;
}

START_TEST(test_split_vertex)
{
    fbf_mesh m = split_vertex(0.0), orig = sphere(2, 0, 0), out;
    fbf_mesh_report r, after;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.coincident_vertices, 1);
    ck_assert_int_eq(r.first_problem_vertex, m.vertex_count - 1);
    ck_assert_int_eq(r.boundary_edges, 4); /* the two edges at each copy, once each */
    r.coincident_vertices = r.boundary_edges = 0;
    ck_assert(nothing_counted(&r));
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_OK);
    ck_assert(meshes_equal(&out, &orig));
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
    /* Apart by 1e-9: coincident only within a tolerance of at least that. */
    m = split_vertex(1e-9);
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.coincident_vertices, 0);
    ck_assert_int_eq(check(&m, 0.5e-9, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.coincident_vertices, 0);
    ck_assert_int_eq(check(&m, 2e-9, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.coincident_vertices, 1);
    ck_assert_int_eq(repair(&m, 2e-9, &out, &after), FBF_OK);
    ck_assert(meshes_equal(&out, &orig)); /* the lowest-numbered vertex keeps its position */
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
    fbf_mesh_free(&orig);
}
END_TEST

/* A chain of vertices each within the tolerance of the next merges whole. */
START_TEST(test_merge_chain)
{
    fbf_mesh m = sphere(1, 3, 3), out;
    fbf_mesh_report r, after;
    const int v = m.triangles[0];
    int k, copy[3];
    for (k = 0; k < 3; k++)
        copy[k] = add_vertex(&m, at(&m, v)[0], at(&m, v)[1], at(&m, v)[2] + 0.75e-3 * (k + 1));
    m.triangles[0] = copy[2]; /* 2.25e-3 from v: only the chain joins them */
    for (k = 0; k < 3; k++)
        add_triangle(&m, copy[0], copy[1], copy[2]); /* used, and degenerate, and duplicated */
    ck_assert_int_eq(check(&m, 1e-3, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.coincident_vertices, 3);
    ck_assert_int_eq(r.duplicate_triangles, 2);
    ck_assert_int_eq(r.degenerate_triangles, 3);
    ck_assert_int_eq(repair(&m, 1e-3, &out, &after), FBF_OK);
    ck_assert_int_eq(out.vertex_count, 42);
    ck_assert_int_eq(out.triangle_count, 80);
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_nan_coordinate)
{
    fbf_mesh m = sphere(2, 0, 0), out;
    fbf_mesh_report r, after;
    m.positions[3 * 7 + 1] = NAN;
    m.positions[3 * 9 + 2] = INFINITY;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.nonfinite_vertices, 2);
    ck_assert_int_eq(r.first_problem_vertex, 7);
    r.nonfinite_vertices = 0;
    ck_assert(nothing_counted(&r));
    ck_assert(isfinite(r.volume));
    ck_assert_int_eq(repair(&m, 1e-6, &out, &after), FBF_E_BAD_MESH);
    ck_assert_int_eq(after.nonfinite_vertices, 2);
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_bad_index)
{
    fbf_mesh m = sphere(2, 0, 0), out;
    fbf_mesh_report r, after;
    m.triangles[3 * 4 + 2] = m.vertex_count + 5;
    m.triangles[3 * 9 + 0] = -1;
    m.triangles[3 * 11 + 1] = INT_MIN;
    m.triangles[3 * 12 + 1] = INT_MAX;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.bad_indices, 4);
    ck_assert_int_le(r.first_problem_triangle, 4); /* 4 or a neighbour on the holes it leaves */
    ck_assert_ptr_nonnull(strstr(r.message, "4 triangles with an index out of range"));
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_E_BAD_MESH);
    ck_assert_int_eq(after.bad_indices, 0); /* dropped: the holes stay */
    ck_assert_int_eq(out.triangle_count, m.triangle_count - 4);
    ck_assert_int_gt(after.boundary_edges, 0);
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_repeated_vertex)
{
    fbf_mesh m = sphere(2, 0, 0), out;
    fbf_mesh_report r, after;
    int first = 30, c;
    for (c = 0; c < 3; c++) { /* its neighbours are on the holes it leaves */
        const int u = other_triangle(&m, 30, m.triangles[3 * 30 + c],
                                     m.triangles[3 * 30 + (c + 1) % 3]);
        first = u < first ? u : first;
    }
    m.triangles[3 * 30 + 1] = m.triangles[3 * 30];
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.repeated_vertex_triangles, 1);
    ck_assert_int_eq(r.degenerate_triangles, 0); /* counted once, as repeated */
    ck_assert_int_eq(r.boundary_edges, 3);       /* it takes no part in the edges */
    ck_assert_int_eq(r.first_problem_triangle, first);
    ck_assert_msg(strncmp(r.message, "1 triangle naming a vertex twice; first triangle with a "
                                     "problem", 62) == 0, "message: %s", r.message);
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_E_BAD_MESH);
    ck_assert_int_eq(after.repeated_vertex_triangles, 0);
    ck_assert_int_eq(after.boundary_edges, 3);
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_degenerate_triangle)
{
    /* A pyramid: apex 4 over the square 0 1 2 3, the base fanned about vertex 5 in it. */
    static const double p[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 1, 0.5, 0.5, 0};
    static const int t[] = {0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4,  /* the sides */
                            1, 0, 5, 2, 1, 5, 3, 2, 5, 0, 3, 5}; /* the base */
    fbf_mesh m, out;
    fbf_mesh_report r, after;
    memset(&m, 0, sizeof m);
    m.vertex_count = 6;
    m.triangle_count = 8;
    m.positions = malloc(sizeof p);
    m.triangles = malloc(sizeof t);
    ck_assert(m.positions && m.triangles);
    memcpy(m.positions, p, sizeof p);
    memcpy(m.triangles, t, sizeof t);
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_OK);
    ck_assert(body_accepts(&m));
    /* Vertex 5 onto the edge 0-1: triangle 4 (1 0 5) has no area. */
    m.positions[3 * 5 + 0] = 0.5;
    m.positions[3 * 5 + 1] = 0.0;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.degenerate_triangles, 1);
    ck_assert_int_eq(r.first_problem_triangle, 4);
    r.degenerate_triangles = 0;
    ck_assert(nothing_counted(&r));
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_E_BAD_MESH); /* not repaired */
    ck_assert_int_eq(after.degenerate_triangles, 1);
    fbf_mesh_free(&out);
    /* An area of half 1e-12 of the diagonal squared (3) is degenerate too, though
     * fbf_body_create would take it; a quarter of the way up is fine. */
    m.positions[3 * 5 + 1] = 3e-12;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.degenerate_triangles, 1);
    ck_assert(body_accepts(&m));
    m.positions[3 * 5 + 1] = 0.25;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_OK);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_duplicate_triangle)
{
    fbf_mesh m = sphere(2, 0, 3), orig = sphere(2, 0, 0), out;
    fbf_mesh_report r, after;
    const int *v = m.triangles + 3 * 3;
    const int first = add_triangle(&m, v[1], v[2], v[0]); /* the same, rotated */
    add_triangle(&m, v[0], v[2], v[1]);                   /* the same, reversed */
    add_triangle(&m, v[0], v[1], v[2]);                   /* the same */
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.duplicate_triangles, 3);
    ck_assert_int_eq(r.first_problem_triangle, first);
    r.duplicate_triangles = 0;
    ck_assert(nothing_counted(&r)); /* the duplicates take no part in the edges */
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_OK);
    ck_assert(meshes_equal(&out, &orig));
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
    fbf_mesh_free(&orig);
}
END_TEST

START_TEST(test_nonmanifold_edge)
{
    fbf_mesh m = sphere(2, 1, 1), out;
    fbf_mesh_report r, after;
    const int a = m.triangles[0], b = m.triangles[1];
    add_triangle(&m, a, b, add_vertex(&m, 0.0, 0.0, 0.0)); /* a fin inside, on edge a-b */
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.nonmanifold_edges, 1);
    ck_assert_int_eq(r.boundary_edges, 2);
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_E_BAD_MESH);
    ck_assert_int_eq(after.nonmanifold_edges, 1);
    ck_assert_int_eq(after.misoriented_edges, 0); /* the sphere's own orientation is kept */
    ck_assert(meshes_equal(&out, &m));
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
}
END_TEST

/* Two disjoint spheres, the second one inward (and one of its triangles flipped again). */
START_TEST(test_two_spheres)
{
    fbf_mesh one = sphere(2, 0, 0), m = sphere(2, 162, 320), out;
    fbf_mesh_report r, after;
    const double v1 = volume_of(&one, 0, one.triangle_count);
    int v, t;
    for (v = 0; v < one.vertex_count; v++)
        add_vertex(&m, at(&one, v)[0] + 5.0, at(&one, v)[1] - 1.0, at(&one, v)[2]);
    for (t = 0; t < one.triangle_count; t++) {
        const int *u = one.triangles + 3 * t;
        add_triangle(&m, u[0] + one.vertex_count, u[2] + one.vertex_count,
                     u[1] + one.vertex_count);
    }
    flip(&m, 400);
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.components, 2);
    ck_assert_int_eq(r.misoriented_edges, 3);
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_OK);
    ck_assert_int_eq(after.components, 2);
    ck_assert_double_eq_tol(volume_of(&out, 0, 320), v1, 1e-12);   /* both outward */
    ck_assert_double_eq_tol(volume_of(&out, 320, 640), v1, 1e-12);
    ck_assert_double_eq_tol(after.volume, 2 * v1, 1e-12);
    ck_assert(body_accepts(&out));
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
    fbf_mesh_free(&one);
}
END_TEST

/* A Moebius-like band cannot be oriented: the repair must end, and report what it left. */
START_TEST(test_unorientable)
{
    enum { SEG = 12 };
    fbf_mesh m, out;
    fbf_mesh_report r, after;
    int k;
    memset(&m, 0, sizeof m);
    m.positions = calloc(3 * 2 * SEG, sizeof(double));
    m.triangles = calloc(3 * 2 * SEG, sizeof(int));
    ck_assert(m.positions && m.triangles);
    for (k = 0; k < SEG; k++) {
        const double a = 2 * 3.14159265358979 * k / SEG, w = 0.3 * cos(a / 2), h = 0.3 * sin(a / 2);
        add_vertex(&m, (1 + w) * cos(a), (1 + w) * sin(a), h);
        add_vertex(&m, (1 - w) * cos(a), (1 - w) * sin(a), -h);
    }
    for (k = 0; k < SEG; k++) {
        const int a0 = 2 * k, b0 = 2 * k + 1;
        int a1 = 2 * (k + 1), b1 = 2 * (k + 1) + 1;
        if (k == SEG - 1) a1 = 1, b1 = 0; /* the half twist */
        add_triangle(&m, a0, a1, b0);
        add_triangle(&m, b0, a1, b1);
    }
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_E_BAD_MESH);
    ck_assert_int_eq(after.misoriented_edges, 1); /* one seam is always left */
    ck_assert_int_eq(after.boundary_edges, r.boundary_edges);
    fbf_mesh_free(&out);
    fbf_mesh_free(&m);
}
END_TEST

/* Random soups: indices partly out of range, repeated, shared positions, NaN. */
START_TEST(test_random_soups)
{
    unsigned long long seed = 0x9e3779b97f4a7c15ull;
    int round;
    for (round = 0; round < 300; round++) {
        fbf_mesh m, out;
        fbf_mesh_report r, after;
        const int nv = 1 + (int)(fabs(test_uniform(&seed)) * 30);
        const int nt = (int)(fabs(test_uniform(&seed)) * 60);
        const double tol = round % 3 == 0 ? 0.0 : 0.3 * fabs(test_uniform(&seed));
        int k;
        memset(&m, 0, sizeof m);
        m.positions = calloc(3 * (size_t)nv, sizeof(double));
        m.triangles = calloc(3 * (size_t)nt + 1, sizeof(int));
        ck_assert(m.positions && m.triangles);
        m.vertex_count = nv;
        m.triangle_count = nt;
        for (k = 0; k < 3 * nv; k++) /* a coarse grid: exact repeats, and near ones */
            m.positions[k] = floor(test_uniform(&seed) * 2.0) * 0.5 +
                             (round % 2 ? 0.1 * test_uniform(&seed) : 0.0);
        if (round % 7 == 1) m.positions[0] = NAN;
        for (k = 0; k < 3 * nt; k++)
            m.triangles[k] = (int)floor((test_uniform(&seed) * 0.55 + 0.5) * nv);
        (void)check(&m, tol, &r);
        (void)repair(&m, tol, &out, &after);
        ck_assert_int_eq(after.bad_indices + after.repeated_vertex_triangles +
                         after.duplicate_triangles + after.unused_vertices +
                         after.coincident_vertices, 0);
        fbf_mesh_free(&out);
        fbf_mesh_free(&m);
    }
}
END_TEST

/* ---- arguments ------------------------------------------------------------------------------- */

START_TEST(test_arguments)
{
    fbf_mesh m = sphere(1, 0, 0), bad, out, zero;
    fbf_mesh_report r;
    memset(&zero, 0, sizeof zero);
    ck_assert_int_eq(fbf_mesh_check(&m, 0.0, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_check(NULL, 0.0, &r), FBF_E_INVALID_ARGUMENT);
    ck_assert_str_ne(r.message, "");
    ck_assert_int_eq(fbf_mesh_check(&m, -1e-9, &r), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(r.first_problem_vertex, -1);
    ck_assert_int_eq(fbf_mesh_check(&m, NAN, &r), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_check(&m, INFINITY, &r), FBF_E_INVALID_ARGUMENT);
    bad = m;
    bad.vertex_count = -1;
    ck_assert_int_eq(fbf_mesh_check(&bad, 0.0, &r), FBF_E_INVALID_ARGUMENT);
    bad = m;
    bad.triangle_count = INT_MAX;
    ck_assert_int_eq(fbf_mesh_check(&bad, 0.0, &r), FBF_E_INVALID_ARGUMENT);
    bad.triangle_count = INT_MAX / 3 + 1;
    ck_assert_int_eq(fbf_mesh_check(&bad, 0.0, &r), FBF_E_INVALID_ARGUMENT);
    bad = m;
    bad.positions = NULL;
    ck_assert_int_eq(fbf_mesh_check(&bad, 0.0, &r), FBF_E_INVALID_ARGUMENT);
    bad = m;
    bad.triangles = NULL;
    ck_assert_int_eq(fbf_mesh_check(&bad, 0.0, &r), FBF_E_INVALID_ARGUMENT);
    /* The repair: out zeroed on every argument error. */
    memset(&out, 0xab, sizeof out);
    ck_assert_int_eq(fbf_mesh_repair(&bad, 0.0, NULL, &out, &r), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(memcmp(&out, &zero, sizeof out), 0);
    ck_assert_int_eq(fbf_mesh_repair(NULL, 0.0, NULL, &out, &r), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_repair(&m, -1.0, NULL, &out, &r), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_repair(&m, 0.0, NULL, NULL, &r), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_repair(&m, 0.0, NULL, &out, NULL), FBF_OK); /* after optional */
    fbf_mesh_free(&out);
    /* A huge tolerance merges everything into one vertex: nothing is left. */
    ck_assert_int_eq(fbf_mesh_repair(&m, 1e300, NULL, &out, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(out.vertex_count, 0);
    ck_assert_int_eq(out.triangle_count, 0);
    fbf_mesh_free(&out);
    ck_assert_int_eq(fbf_mesh_check(&m, DBL_MAX, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.coincident_vertices, 41);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_empty_and_tiny)
{
    fbf_mesh m, out;
    fbf_mesh_report r, after;
    static const double p[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    static const int t[] = {0, 1, 2, 0, 2, 1};
    memset(&m, 0, sizeof m); /* 0 vertices, 0 triangles, NULL arrays */
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert(nothing_counted(&r));
    ck_assert_int_eq(r.components, 0);
    ck_assert(r.volume == 0.0);
    ck_assert_str_ne(r.message, "");
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_E_BAD_MESH);
    ck_assert_int_eq(out.vertex_count, 0);
    fbf_mesh_free(&out);
    /* Triangles and no vertices: every index out of range. */
    m.triangle_count = 2;
    m.triangles = (int *)t;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.bad_indices, 2);
    /* Two triangles back to back: closed and consistent, but a body needs 4. */
    m.vertex_count = 3;
    m.positions = (double *)p;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.duplicate_triangles, 1);
    ck_assert_int_eq(repair(&m, 0.0, &out, &after), FBF_E_BAD_MESH);
    ck_assert_int_eq(out.triangle_count, 1);
    ck_assert_int_eq(after.boundary_edges, 3);
    fbf_mesh_free(&out);
    /* Vertices only. */
    m.triangle_count = 0;
    m.triangles = NULL;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert_int_eq(r.unused_vertices, 3);
    ck_assert_int_eq(r.first_problem_vertex, 0);
}
END_TEST

/* What fbf_body_create refuses beyond the counts comes through its own message. */
START_TEST(test_body_create_word)
{
    fbf_mesh m = sphere(2, 0, 0);
    fbf_mesh_report r;
    double best = INFINITY;
    int v, c, near = -1;
    /* Vertex 0 moved to 1e-12 from the nearest vertex it shares no triangle with: the surface
     * folds through itself, nothing is counted, and fbf_body_create refuses the pair. */
    for (v = 1; v < m.vertex_count; v++) {
        double d = 0;
        if (other_triangle(&m, -1, 0, v) >= 0) continue;
        for (c = 0; c < 3; c++) d += (at(&m, v)[c] - at(&m, 0)[c]) * (at(&m, v)[c] - at(&m, 0)[c]);
        if (d < best) best = d, near = v;
    }
    ck_assert_int_ge(near, 0);
    for (c = 0; c < 3; c++) m.positions[c] = at(&m, near)[c] + (c == 0 ? 1e-12 : 0.0);
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert(nothing_counted(&r));
    ck_assert_ptr_nonnull(strstr(r.message, "closer than"));
    ck_assert_int_eq(check(&m, 1e-9, &r), FBF_E_BAD_MESH); /* within the tolerance: counted */
    ck_assert_int_eq(r.coincident_vertices, 1);
    fbf_mesh_free(&m);
    /* A sphere of radius 1e-60: its areas would underflow. */
    m = sphere(0, 0, 0);
    for (v = 0; v < 3 * m.vertex_count; v++) m.positions[v] *= 1e-60;
    ck_assert_int_eq(check(&m, 0.0, &r), FBF_E_BAD_MESH);
    ck_assert(nothing_counted(&r));
    ck_assert_ptr_nonnull(strstr(r.message, "extent"));
    fbf_mesh_free(&m);
}
END_TEST

/* ---- allocations ----------------------------------------------------------------------------- */

typedef struct alloc_case {
    const fbf_mesh *mesh;
    double tol;
    int repair;       /* 0: fbf_mesh_check, 1: fbf_mesh_repair */
    fbf_status want;  /* the status without a failing allocation */
    fbf_mesh_report report; /* the report then */
} alloc_case;

static fbf_status alloc_case_run(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    alloc_case *c = ctx;
    fbf_mesh_report r, zero;
    fbf_mesh out, m = *c->mesh;
    fbf_status st;
    memset(&zero, 0, sizeof zero);
    (void)state;
    if (c->repair) {
        st = fbf_mesh_repair(c->mesh, c->tol, a, &out, &r);
        if (st == c->want) fbf_mesh_free(&out);
        else ck_assert(out.positions == NULL && out.triangles == NULL);
    } else {
        m.allocator = *a; /* the check allocates through the mesh's allocator */
        st = fbf_mesh_check(&m, c->tol, &r);
    }
    if (st == FBF_E_NOMEM) {
        ck_assert_int_eq(r.unused_vertices + r.boundary_edges + r.components, 0);
        return st;
    }
    ck_assert_int_eq(st, c->want);
    ck_assert_int_eq(memcmp(&r, &c->report, sizeof r), 0);
    return FBF_OK;
}

static void fail_each(const fbf_mesh *m, double tol, int repair_it)
{
    alloc_case c;
    fbf_mesh out;
    memset(&c, 0, sizeof c);
    c.mesh = m;
    c.tol = tol;
    c.repair = repair_it;
    if (repair_it) {
        c.want = fbf_mesh_repair(m, tol, NULL, &out, &c.report);
        fbf_mesh_free(&out);
    } else {
        c.want = fbf_mesh_check(m, tol, &c.report);
    }
    ck_assert_int_ge(for_each_failing_allocation(alloc_case_run, &c, 200), 4);
}

START_TEST(test_allocation_failures)
{
    fbf_mesh liver = test_load_mesh("liver.obj"), s = split_vertex(0.0), clean = sphere(1, 0, 0);
    flip(&s, 50);
    fail_each(&liver, 0.0, 0);
    fail_each(&liver, 0.0, 1);
    fail_each(&s, 0.0, 0);
    fail_each(&s, 0.0, 1);
    fail_each(&clean, 1e-6, 0); /* FBF_OK: fbf_body_create's validation allocates too */
    fail_each(&clean, 1e-6, 1);
    fbf_mesh_free(&liver);
    fbf_mesh_free(&s);
    fbf_mesh_free(&clean);
}
END_TEST

Suite *mesh_check_suite(void)
{
    Suite *s = suite_create("mesh_check");
    TCase *liver = tcase_create("liver");
    TCase *synthetic = tcase_create("synthetic");
    TCase *edge = tcase_create("arguments");
    TCase *nomem = tcase_create("nomem");

    tcase_add_test(liver, test_liver_check);
    tcase_add_test(liver, test_liver_repair);
    tcase_add_test(liver, test_public_meshes);
    tcase_add_test(liver, test_bunny_and_cow);
    tcase_set_timeout(liver, 60);
    suite_add_tcase(s, liver);

    tcase_add_test(synthetic, test_clean_sphere);
    tcase_add_test(synthetic, test_flipped_triangle);
    tcase_add_test(synthetic, test_all_flipped);
    tcase_add_test(synthetic, test_removed_triangle);
    tcase_add_test(synthetic, test_split_vertex);
    tcase_add_test(synthetic, test_merge_chain);
    tcase_add_test(synthetic, test_nan_coordinate);
    tcase_add_test(synthetic, test_bad_index);
    tcase_add_test(synthetic, test_repeated_vertex);
    tcase_add_test(synthetic, test_degenerate_triangle);
    tcase_add_test(synthetic, test_duplicate_triangle);
    tcase_add_test(synthetic, test_nonmanifold_edge);
    tcase_add_test(synthetic, test_two_spheres);
    tcase_add_test(synthetic, test_unorientable);
    tcase_add_test(synthetic, test_random_soups);
    tcase_set_timeout(synthetic, 60);
    suite_add_tcase(s, synthetic);

    tcase_add_test(edge, test_arguments);
    tcase_add_test(edge, test_empty_and_tiny);
    tcase_add_test(edge, test_body_create_word);
    suite_add_tcase(s, edge);

    tcase_add_test(nomem, test_allocation_failures);
    tcase_set_timeout(nomem, 60);
    suite_add_tcase(s, nomem);
    return s;
}
