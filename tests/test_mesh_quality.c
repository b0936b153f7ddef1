/* fbf_mesh_quality (issue 20): slivers, creases and fold-backs as warnings. Every count, worst
 * triangle and worst edge is checked against measures computed here another way (the radius
 * ratio from Heron's area and the circle radii, normals' angles from acos of their dot, edges
 * found through each vertex's triangles), on liver-smooth.obj (the sliver on a crease that made
 * the step refuse it), clean meshes and small solids of known angles. */
#include "fiberfluid.h"
#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* ---- the reference measures ------------------------------------------------------------------ */

static const double *corner(const fbf_mesh *m, int t, int c)
{
    return m->positions + 3 * m->triangles[3 * t + c];
}

static double distance(const double *p, const double *q)
{
    const double x = p[0] - q[0], y = p[1] - q[1], z = p[2] - q[2];
    return sqrt(x * x + y * y + z * z);
}

/* Side k of triangle t: from corner k to corner k + 1. */
static double side(const fbf_mesh *m, int t, int k)
{
    return distance(corner(m, t, k), corner(m, t, (k + 1) % 3));
}

/* Heron's area from the three sides. */
static double heron_area(const fbf_mesh *m, int t)
{
    const double a = side(m, t, 0), b = side(m, t, 1), c = side(m, t, 2), s = (a + b + c) / 2;
    return sqrt(fmax(s * (s - a) * (s - b) * (s - c), 0.0));
}

/* 2 r / R: r = area / s the inscribed circle's radius, R = a b c / (4 area) the circumscribed. */
static double ref_radius_ratio(const fbf_mesh *m, int t)
{
    const double a = side(m, t, 0), b = side(m, t, 1), c = side(m, t, 2);
    const double area = heron_area(m, t), r = area / ((a + b + c) / 2);
    const double big_r = a * b * c / (4 * area);
    return 2 * r / big_r;
}

static void unit_normal(const fbf_mesh *m, int t, double n[3])
{
    const double *a = corner(m, t, 0), *b = corner(m, t, 1), *c = corner(m, t, 2);
    double len;
    n[0] = (b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1]);
    n[1] = (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]);
    n[2] = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    n[0] /= len, n[1] /= len, n[2] /= len;
}

static double normals_dot(const fbf_mesh *m, int s, int t)
{
    double a[3], b[3];
    unit_normal(m, s, a);
    unit_normal(m, t, b);
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The angle between the two triangles' normals, in degrees. */
static double ref_angle(const fbf_mesh *m, int s, int t)
{
    return acos(fmax(-1.0, fmin(1.0, normals_dot(m, s, t)))) * 180 / PI;
}

/* What the reference counts over a closed, consistently oriented mesh. */
typedef struct ref_quality {
    int slivers;
    double worst_ratio;
    int edges, creases, fold_backs;
    double worst_angle;
} ref_quality;

/* The triangle other than t that has the directed edge b -> a (t's edge a -> b reversed),
 * searched among the triangles of vertex a (star[start[a] .. start[a + 1])); -1 for none. */
static int twin(const fbf_mesh *m, const int *start, const int *star, int t, int a, int b)
{
    int k, c;
    for (k = start[a]; k < start[a + 1]; k++) {
        const int u = star[k];
        for (c = 0; c < 3 && u != t; c++)
            if (m->triangles[3 * u + c] == b && m->triangles[3 * u + (c + 1) % 3] == a) return u;
    }
    return -1;
}

static ref_quality reference(const fbf_mesh *m)
{
    ref_quality q;
    int *start = calloc((size_t)m->vertex_count + 2, sizeof *start);
    int *star = malloc(3 * sizeof *star * (size_t)m->triangle_count + 1);
    int t, c, v;
    ck_assert_ptr_nonnull(start);
    ck_assert_ptr_nonnull(star);
    memset(&q, 0, sizeof q);
    q.worst_ratio = 1;
    for (t = 0; t < 3 * m->triangle_count; t++) start[m->triangles[t] + 2]++;
    for (v = 0; v < m->vertex_count; v++) start[v + 2] += start[v + 1];
    for (t = 0; t < m->triangle_count; t++)
        for (c = 0; c < 3; c++) star[start[m->triangles[3 * t + c] + 1]++] = t;
    for (t = 0; t < m->triangle_count; t++) {
        const double rho = ref_radius_ratio(m, t);
        q.slivers += rho < 0.1;
        q.worst_ratio = fmin(q.worst_ratio, rho);
        for (c = 0; c < 3; c++) {
            const int a = m->triangles[3 * t + c], b = m->triangles[3 * t + (c + 1) % 3];
            const int u = twin(m, start, star, t, a, b);
            double angle;
            ck_assert_int_ge(u, 0); /* closed and consistently oriented */
            if (u < t) continue;    /* each edge once, from its lower triangle */
            angle = ref_angle(m, t, u);
            q.edges++;
            q.creases += angle > 60;
            q.fold_backs += angle > 120;
            q.worst_angle = fmax(q.worst_angle, angle);
        }
    }
    free(start);
    free(star);
    return q;
}

/* The library's report agrees with the reference. The worst triangle and edge are checked by
 * their measures: of several equal to rounding (a sphere's congruent triangles), either may
 * come first. */
static void assert_agrees(const fbf_mesh *m, const fbf_mesh_quality_report *q)
{
    const ref_quality r = reference(m);
    const int *e = q->worst_edge, *et = q->worst_edge_triangles;
    int k, shared = 0;
    ck_assert_int_eq(q->measured_triangles, m->triangle_count);
    ck_assert_int_eq(q->slivers, r.slivers);
    ck_assert(q->worst_triangle >= 0 && q->worst_triangle < m->triangle_count);
    ck_assert_msg(fabs(q->worst_radius_ratio - r.worst_ratio) <= 1e-9 * r.worst_ratio + 1e-15,
                  "radius ratio %.17g, reference %.17g", q->worst_radius_ratio, r.worst_ratio);
    ck_assert(fabs(ref_radius_ratio(m, q->worst_triangle) - r.worst_ratio) <= 1e-9 * r.worst_ratio);
    /* the worst edge is an edge of both its triangles */
    for (k = 0; k < 3; k++)
        shared += (m->triangles[3 * et[0] + k] == e[0] || m->triangles[3 * et[0] + k] == e[1]) +
                  (m->triangles[3 * et[1] + k] == e[0] || m->triangles[3 * et[1] + k] == e[1]);
    ck_assert_int_eq(shared, 4);
    ck_assert(e[0] < e[1] && et[0] < et[1]);
    ck_assert_int_eq(q->measured_edges, r.edges);
    ck_assert_int_eq(q->creases, r.creases);
    ck_assert_int_eq(q->fold_backs, r.fold_backs);
    ck_assert_msg(fabs(q->worst_edge_angle - r.worst_angle) < 1e-6, "angle %.17g, reference %.17g",
                  q->worst_edge_angle, r.worst_angle);
    ck_assert_msg(fabs(ref_angle(m, q->worst_edge_triangles[0], q->worst_edge_triangles[1]) -
                       r.worst_angle) < 1e-6, "the worst edge's triangles");
}

static fbf_mesh_quality_report quality(const fbf_mesh *m)
{
    fbf_mesh_quality_report q;
    memset(&q, 0xA5, sizeof q);
    ck_assert_int_eq(fbf_mesh_quality(m, &q), FBF_OK);
    return q;
}

/* ---- liver-smooth.obj: the sliver on a crease ------------------------------------------------ */

static int compare_doubles(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The triangle 1957: a sliver (sides 0.08, 0.45, 0.37, area 0.0015 against a median of
 * 0.016) on a crease, one neighbour folded back (normals' dot -0.88): the worst triangle and
 * the worst edge, both warnings only (the check, the repair and the count of what they see are
 * unchanged). */
START_TEST(test_liver_smooth)
{
    fbf_mesh m = test_load_mesh("liver-smooth.obj"), fixed;
    fbf_mesh_quality_report q = quality(&m), after;
    fbf_mesh_report r;
    double *areas = malloc(sizeof *areas * (size_t)m.triangle_count), median;
    int t;
    ck_assert_ptr_nonnull(areas);
    assert_agrees(&m, &q);
    ck_assert_int_eq(q.worst_triangle, 1957);
    ck_assert_msg(fabs(side(&m, 1957, 0) - 0.08) < 0.005 && fabs(side(&m, 1957, 1) - 0.45) < 0.005 &&
                      fabs(side(&m, 1957, 2) - 0.37) < 0.005,
                  "sides %g %g %g", side(&m, 1957, 0), side(&m, 1957, 1), side(&m, 1957, 2));
    ck_assert(fabs(ref_radius_ratio(&m, 1957) - q.worst_radius_ratio) < 1e-9);
    ck_assert(q.worst_radius_ratio < 0.01);
    ck_assert(fabs(q.worst_triangle_area - heron_area(&m, 1957)) < 1e-12);
    ck_assert(fabs(q.worst_triangle_area - 0.0015) < 0.00005);
    for (t = 0; t < m.triangle_count; t++) areas[t] = heron_area(&m, t);
    qsort(areas, (size_t)m.triangle_count, sizeof *areas, compare_doubles);
    median = (areas[m.triangle_count / 2 - 1] + areas[m.triangle_count / 2]) / 2; /* 4384: even */
    ck_assert(fabs(q.median_area - median) < 1e-12 && fabs(median - 0.016) < 0.0005);
    ck_assert_int_eq(q.slivers, 10);
    ck_assert_int_eq(q.creases, 27);
    ck_assert_int_eq(q.fold_backs, 3);
    /* the worst edge is the sliver's own, with the neighbour folded back on it */
    ck_assert(q.worst_edge[0] == 59 && q.worst_edge[1] == 1535);
    ck_assert(q.worst_edge_triangles[0] == 94 && q.worst_edge_triangles[1] == 1957);
    ck_assert(fabs(normals_dot(&m, 94, 1957) + 0.88) < 0.005);
    ck_assert(fabs(q.worst_edge_angle - 152.1) < 0.05);
    ck_assert_msg(strstr(q.message, "10 sliver triangles (radius ratio below 0.1; the worst, "
                                    "triangle 1957: 0.00293)") != NULL, "%s", q.message);
    ck_assert_msg(strstr(q.message, "27 crease edges (normals more than 60 degrees apart; 3 "
                                    "fold-backs, more than 120; the worst, edge 59-1535 of "
                                    "triangles 94 and 1957: 152.1 degrees)") != NULL,
                  "%s", q.message);
    /* warnings: the check passes, the repair changes nothing and leaves them */
    ck_assert_int_eq(fbf_mesh_check(&m, 0.0, &r), FBF_OK);
    ck_assert_int_eq(fbf_mesh_repair(&m, 0.0, NULL, &fixed, &r), FBF_OK);
    ck_assert_int_eq(fixed.triangle_count, m.triangle_count);
    after = quality(&fixed);
    ck_assert_int_eq(memcmp(&after, &q, sizeof q), 0);
    fbf_mesh_free(&fixed);
    fbf_mesh_free(&m);
    free(areas);
}
END_TEST

/* The other public meshes the issue names: the counts agree with the reference. */
START_TEST(test_public_meshes)
{
    static const char *const names[] = {"cow.obj", "fandisk.obj", "liver2.obj", "malleus.obj"};
    size_t k;
    for (k = 0; k < sizeof names / sizeof names[0]; k++) {
        fbf_mesh m = test_load_mesh(names[k]);
        const fbf_mesh_quality_report q = quality(&m);
        assert_agrees(&m, &q); /* cow: a non-manifold vertex, but every edge has two triangles */
        if (k == 0) ck_assert(q.slivers == 20 && q.creases == 302 && q.fold_backs == 22);
        if (k == 1) ck_assert(q.slivers == 0 && q.creases == 700 && q.fold_backs == 0); /* CAD */
        if (k == 2) ck_assert(q.slivers == 0 && q.creases == 0 && q.message[0] == '\0');
        fbf_mesh_free(&m);
    }
}
END_TEST

/* ball.obj and the icospheres have no warning; the octahedron's 12 edges are creases. */
START_TEST(test_clean_meshes)
{
    fbf_mesh m = test_load_mesh("ball.obj");
    fbf_mesh_quality_report q = quality(&m);
    int s;
    assert_agrees(&m, &q);
    ck_assert(q.slivers == 0 && q.creases == 0 && q.fold_backs == 0 && q.message[0] == '\0');
    ck_assert(q.worst_radius_ratio > 0.5 && q.worst_edge_angle < 23);
    fbf_mesh_free(&m);
    for (s = 0; s <= 4; s++) {
        ck_assert_int_eq(fbf_mesh_icosphere(s, 1.0, NULL, &m), FBF_OK);
        q = quality(&m);
        assert_agrees(&m, &q);
        ck_assert(q.slivers == 0 && q.creases == 0 && q.message[0] == '\0');
        ck_assert_int_eq(q.measured_edges, 3 * m.triangle_count / 2);
        fbf_mesh_free(&m);
    }
    ck_assert_int_eq(fbf_mesh_octahedron(1.0, NULL, &m), FBF_OK);
    q = quality(&m);
    assert_agrees(&m, &q);
    ck_assert(q.creases == 12 && q.fold_backs == 0 && q.slivers == 0);
    ck_assert(fabs(q.worst_radius_ratio - 1) < 1e-12);
    ck_assert(fabs(q.worst_edge_angle - acos(1.0 / 3) * 180 / PI) < 1e-9); /* 180 - 109.47 */
    ck_assert_msg(strncmp(q.message, "12 crease edges (normals more than 60 degrees apart; the "
                                     "worst, edge ", 62) == 0 &&
                      strstr(q.message, ": 70.5 degrees)") != NULL, "%s", q.message);
    fbf_mesh_free(&m);
}
END_TEST

/* ---- small solids of known angles ------------------------------------------------------------ */

/* The tetrahedron (0,0,0), (len,0,0), (0,1,0), (0,0,1), outward, and room for 4 more vertices
 * and triangles. */
static fbf_mesh corner_tetrahedron(double len)
{
    static const int tri[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    fbf_mesh m;
    memset(&m, 0, sizeof m);
    m.positions = calloc(3 * 8, sizeof(double));
    m.triangles = calloc(3 * 8, sizeof(int));
    ck_assert_ptr_nonnull(m.positions);
    ck_assert_ptr_nonnull(m.triangles);
    m.vertex_count = 4, m.triangle_count = 4;
    m.positions[3] = len, m.positions[7] = 1, m.positions[11] = 1;
    memcpy(m.triangles, tri, sizeof tri);
    return m;
}

static void free_owned(fbf_mesh *m)
{
    free(m->positions);
    free(m->triangles);
}

/* The corner tetrahedron: three right isosceles faces (2 r / R = 2 (sqrt 2 - 1)) meeting at 90
 * degrees, each folded back on the slanted face (normals acos(-1/sqrt 3) = 125.3 degrees
 * apart). Stretched along x (len 5, 100) the faces along x turn into needles: slivers when
 * 2 r / R < 0.1, as the reference says. */
START_TEST(test_corner_tetrahedron)
{
    const double lens[] = {1, 5, 100};
    size_t k;
    for (k = 0; k < sizeof lens / sizeof lens[0]; k++) {
        fbf_mesh m = corner_tetrahedron(lens[k]);
        fbf_mesh_quality_report q = quality(&m);
        fbf_mesh_report r;
        assert_agrees(&m, &q);
        ck_assert_int_eq(fbf_mesh_check(&m, 0.0, &r), FBF_OK);
        if (k == 0) {
            ck_assert(fabs(q.worst_radius_ratio - 2 * (sqrt(2) - 1)) < 1e-12);
            ck_assert(q.worst_triangle < 3); /* a right one, not the equilateral */
            ck_assert(q.creases == 6 && q.fold_backs == 3 && q.slivers == 0);
            ck_assert(fabs(q.worst_edge_angle - acos(-1 / sqrt(3)) * 180 / PI) < 1e-9);
            ck_assert(q.worst_edge[0] >= 1 && q.worst_edge_triangles[1] == 3); /* slanted face's */
        }
        if (k == 2) ck_assert_int_eq(q.slivers, 3); /* 2 r / R about 0.02, 0.02 and 0.028 */
        free_owned(&m);
    }
}
END_TEST

/* Only sound triangles and the edges of exactly two of them, run opposite ways, are measured: a
 * degenerate triangle and a duplicate are left out (as fbf_mesh_check leaves them out of the
 * edges), so is an edge of three triangles (a fin on edge 0-1), and the edges of a flipped
 * triangle (they run one way in both triangles: no false fold-back). */
START_TEST(test_what_is_measured)
{
    fbf_mesh m = corner_tetrahedron(1), s;
    fbf_mesh_quality_report q;
    double *p = m.positions + 3 * 4;
    int k;
    p[0] = 0.5; /* vertex 4: the middle of edge 0-1 */
    p[3] = 0.5, p[4] = -1, p[5] = 0.5; /* vertex 5: the fin's tip */
    m.vertex_count = 6;
    m.triangles[12] = 0, m.triangles[13] = 1, m.triangles[14] = 4; /* degenerate */
    m.triangles[15] = 0, m.triangles[16] = 2, m.triangles[17] = 1; /* duplicate of 0 */
    m.triangle_count = 6;
    q = quality(&m);
    ck_assert_int_eq(q.measured_triangles, 4);
    ck_assert_int_eq(q.measured_edges, 6);
    ck_assert(q.slivers == 0 && fabs(q.worst_radius_ratio - 2 * (sqrt(2) - 1)) < 1e-12);
    m.triangles[18] = 0, m.triangles[19] = 1, m.triangles[20] = 5; /* the fin */
    m.triangle_count = 7;
    q = quality(&m);
    ck_assert_int_eq(q.measured_triangles, 5);
    ck_assert_int_eq(q.measured_edges, 5); /* 0-1 has three triangles, the fin's others one */
    free_owned(&m);
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &s), FBF_OK);
    q = quality(&s);
    ck_assert(q.measured_edges == 480 && q.fold_backs == 0);
    k = s.triangles[1]; /* triangle 0 flipped */
    s.triangles[1] = s.triangles[2];
    s.triangles[2] = k;
    q = quality(&s);
    ck_assert_int_eq(q.measured_triangles, 320);
    ck_assert_int_eq(q.measured_edges, 477);
    ck_assert(q.fold_backs == 0 && q.creases == 0 && q.message[0] == '\0');
    fbf_mesh_free(&s);
}
END_TEST

/* ---- the sized call, arguments, allocation failures ------------------------------------------ */

START_TEST(test_sized_and_arguments)
{
    fbf_mesh m = corner_tetrahedron(1), bad;
    fbf_mesh_quality_report full = quality(&m), part;
    unsigned char big[sizeof(fbf_mesh_quality_report) + 16];
    const size_t cut = offsetof(fbf_mesh_quality_report, worst_triangle);
    size_t k;
    /* a larger size: the report, then zeros */
    memset(big, 0xA5, sizeof big);
    ck_assert_int_eq(fbf_mesh_quality_sized(&m, (fbf_mesh_quality_report *)(void *)big, sizeof big),
                     FBF_OK);
    ck_assert_int_eq(memcmp(big, &full, sizeof full), 0);
    for (k = sizeof full; k < sizeof big; k++) ck_assert_uint_eq(big[k], 0);
    /* a smaller one (an older header): that much, nothing after it */
    memset(&part, 0xA5, sizeof part);
    ck_assert_int_eq(fbf_mesh_quality_sized(&m, &part, cut), FBF_OK);
    ck_assert_int_eq(memcmp(&part, &full, cut), 0);
    for (k = cut; k < sizeof part; k++) ck_assert_uint_eq(((unsigned char *)&part)[k], 0xA5);
    ck_assert_int_eq(fbf_mesh_quality_sized(&m, NULL, sizeof part), FBF_E_INVALID_ARGUMENT);
    memset(&part, 0xA5, sizeof part);
    ck_assert_int_eq(fbf_mesh_quality_sized(&m, &part, 0), FBF_E_INVALID_ARGUMENT);
    ck_assert_uint_eq(((unsigned char *)&part)[0], 0xA5); /* size 0: nothing written */
    /* bad meshes: the status, a message, counts zeroed, worst indices -1 */
    ck_assert_int_eq(fbf_mesh_quality(NULL, &part), FBF_E_INVALID_ARGUMENT);
    ck_assert_str_eq(part.message, "fbf_mesh_quality: mesh is NULL");
    ck_assert(part.slivers == 0 && part.worst_triangle == -1 && part.worst_edge[0] == -1);
    bad = m;
    bad.triangle_count = -1;
    ck_assert_int_eq(fbf_mesh_quality(&bad, &part), FBF_E_INVALID_ARGUMENT);
    ck_assert_str_eq(part.message, "fbf_mesh_quality: negative vertex or triangle count");
    bad = m;
    bad.positions = NULL;
    ck_assert_int_eq(fbf_mesh_quality(&bad, &part), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(part.message, "NULL with a nonzero count"));
    /* an empty mesh and one with an index out of range: nothing or the sound rest measured */
    bad = m;
    bad.vertex_count = bad.triangle_count = 0;
    part = quality(&bad);
    ck_assert(part.measured_triangles == 0 && part.worst_triangle == -1 && part.median_area == 0);
    ck_assert(part.worst_radius_ratio == 1 && part.message[0] == '\0');
    m.triangles[0] = 7;
    part = quality(&m);
    ck_assert(part.measured_triangles == 3 && part.worst_triangle > 0);
    free_owned(&m);
}
END_TEST

typedef struct alloc_case {
    const fbf_mesh *mesh;
    fbf_mesh_quality_report want;
} alloc_case;

static fbf_status alloc_case_run(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    const alloc_case *c = ctx;
    fbf_mesh m = *c->mesh;
    fbf_mesh_quality_report q;
    fbf_status st;
    (void)state;
    m.allocator = *a; /* scratch from the mesh's allocator */
    st = fbf_mesh_quality(&m, &q);
    if (st == FBF_E_NOMEM) {
        ck_assert_str_eq(q.message, "fbf_mesh_quality: out of memory");
        ck_assert(q.slivers == 0 && q.creases == 0 && q.worst_triangle == -1);
        return st;
    }
    ck_assert_int_eq(st, FBF_OK);
    ck_assert_int_eq(memcmp(&q, &c->want, sizeof q), 0);
    return st;
}

START_TEST(test_allocation_failures)
{
    fbf_mesh m = test_load_mesh("liver.obj");
    alloc_case c;
    c.mesh = &m;
    c.want = quality(&m);
    ck_assert_int_ge(for_each_failing_allocation(alloc_case_run, &c, 20), 4);
    fbf_mesh_free(&m);
}
END_TEST

Suite *mesh_quality_suite(void)
{
    Suite *s = suite_create("mesh_quality");
    TCase *files = tcase_create("public meshes");
    TCase *solids = tcase_create("solids");
    TCase *api = tcase_create("api");
    tcase_add_test(files, test_liver_smooth);
    tcase_add_test(files, test_public_meshes);
    tcase_add_test(files, test_clean_meshes);
    tcase_set_timeout(files, 60);
    suite_add_tcase(s, files);
    tcase_add_test(solids, test_corner_tetrahedron);
    tcase_add_test(solids, test_what_is_measured);
    suite_add_tcase(s, solids);
    tcase_add_test(api, test_sized_and_arguments);
    tcase_add_test(api, test_allocation_failures);
    suite_add_tcase(s, api);
    return s;
}
