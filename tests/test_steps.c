/* Issue 11, steps you can trust: the exact volume after every increment (the sphere, the culled
 * torus and liver2; both modes, every solver, both boundary conditions), the orders of Euler and
 * midpoint stepping, FBF_E_DIVERGED or a valid body on the cases that used to run off, the
 * target volume, answers that do not depend on the units, the step's statistics, the
 * displacement limit and the def's new fields, and adaptive increments. */
#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const fbf_solver all_solvers[4] = {FBF_SOLVER_DENSE_LU, FBF_SOLVER_BLOCK,
                                          FBF_SOLVER_SPARSE, FBF_SOLVER_SPARSE_LU};

/* ---------------------------------------------------------------------------------------------
 * Meshes, bodies and loads.
 */

static void sphere_mesh(fbf_mesh *m)
{
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, m), FBF_OK);
}

static void load_mesh(const char *name, fbf_mesh *m)
{
    char path[1024], err[256] = "";
    fbf_status st = fbf_mesh_load_obj(test_mesh_path(name, path, sizeof path), NULL, m, err,
                                      sizeof err);
    ck_assert_msg(st == FBF_OK, "%s: %s (%s)", path, fbf_status_string(st), err);
}

static fbf_body *create(const fbf_body_def *def)
{
    fbf_body *b = NULL;
    char err[256] = "";
    fbf_status st = fbf_body_create_ex(def, &b, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "create: %s (%s)", fbf_status_string(st), err);
    return b;
}

/* The paper's sphere material (Y = gamma = 3, rho = 1) in mode. */
static fbf_body_def sphere_def(const fbf_mesh *m, fbf_mode mode)
{
    fbf_body_def def = test_sphere_def(m, mode);
    def.density = 1.0;
    return def;
}

/* Y = 3, gamma = 1, concave fibers culled: the material of test_concave.c. */
static fbf_body_def culled_def(const fbf_mesh *m, fbf_mode mode)
{
    fbf_body_def def = test_def_for_mesh(m);
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 1.0;
    def.cull_concave = 1;
    def.mode = mode;
    return def;
}

static void fix_cap(fbf_body *b, const fbf_mesh *m)
{
    ck_assert_int_eq(test_fix_z_at_least(b, m, 0.8 - 1e-9), FBF_OK);
}

/* Fixes every vertex within 10 % of the z extent below the highest one. */
static void fix_top(fbf_body *b, const fbf_mesh *m)
{
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    int i;
    for (i = 0; i < m->vertex_count; i++) {
        lo = fmin(lo, m->positions[3 * i + 2]);
        hi = fmax(hi, m->positions[3 * i + 2]);
    }
    ck_assert_int_eq(test_fix_z_at_least(b, m, hi - 0.1 * (hi - lo)), FBF_OK);
}

/* culled_def's material, linear: a body of a real (concave) mesh. */
static fbf_body *create_culled_linear(const fbf_mesh *m)
{
    const fbf_body_def def = culled_def(m, FBF_MODE_LINEAR);
    return create(&def);
}

/* The paper's sphere from def, its cap fixed. */
static fbf_body *sphere_body(const fbf_mesh *m, const fbf_body_def *def)
{
    fbf_body *b = create(def);
    fix_cap(b, m);
    return b;
}

static void set_gravity(fbf_body *b, double gz)
{
    const double a[3] = {0.0, 0.0, gz};
    ck_assert_int_eq(fbf_body_set_acceleration(b, a), FBF_OK);
}

static int lowest_vertex(const fbf_mesh *m)
{
    int i, v = 0;
    for (i = 1; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] < m->positions[3 * v + 2]) v = i;
    return v;
}

static void step_ok(fbf_body *b, int increments)
{
    fbf_status st = fbf_body_step(b, increments);
    ck_assert_msg(st == FBF_OK, "step(%d): %s (%s)", increments, fbf_status_string(st),
                  fbf_body_last_error(b));
}

/* ---------------------------------------------------------------------------------------------
 * Independent read-outs: positions, distances, the enclosed volume, inverted triangles.
 */

static double *new_xyz(int n)
{
    double *x = calloc(3 * (size_t)n, sizeof *x);
    ck_assert_ptr_nonnull(x);
    return x;
}

static double *positions_of(const fbf_body *b)
{
    double *x = new_xyz(fbf_body_vertex_count(b));
    ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
    return x;
}

static double max_vertex_distance(const double *a, const double *b, int n)
{
    double worst = 0.0;
    int i;
    for (i = 0; i < n; i++) {
        const double dx = a[3 * i] - b[3 * i], dy = a[3 * i + 1] - b[3 * i + 1],
                     dz = a[3 * i + 2] - b[3 * i + 2];
        worst = fmax(worst, sqrt(dx * dx + dy * dy + dz * dz));
    }
    return worst;
}

/* The largest |u| over the vertices of b, or over those with rest z >= zmin. */
static double max_displacement_above(const fbf_body *b, const fbf_mesh *m, double zmin)
{
    double *u = new_xyz(m->vertex_count), *zero = new_xyz(1), worst = 0.0;
    int i;
    ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
    for (i = 0; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] >= zmin)
            worst = fmax(worst, max_vertex_distance(u + 3 * i, zero, 1));
    free(u);
    free(zero);
    return worst;
}

static double max_displacement(const fbf_body *b, const fbf_mesh *m)
{
    return max_displacement_above(b, m, -HUGE_VAL);
}

/* The volume m's triangles enclose at positions x: sum of det(a-o, b-o, c-o) / 6 about the
 * centroid o of the vertices (computed here, not by the library). */
static double enclosed_volume(const double *x, const fbf_mesh *m)
{
    double o[3] = {0.0, 0.0, 0.0}, v = 0.0;
    int i, t, k;
    for (i = 0; i < m->vertex_count; i++)
        for (k = 0; k < 3; k++) o[k] += x[3 * i + k] / m->vertex_count;
    for (t = 0; t < m->triangle_count; t++) {
        double p[3][3];
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++) p[i][k] = x[3 * m->triangles[3 * t + i] + k] - o[k];
        v += p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) -
             p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
             p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0]);
    }
    return v / 6.0;
}

typedef struct directed_edge {
    int from, to, triangle;
} directed_edge;

static int edge_cmp(const void *a, const void *b)
{
    const directed_edge *p = a, *q = b;
    if (p->from != q->from) return p->from < q->from ? -1 : 1;
    return (p->to > q->to) - (p->to < q->to);
}

/* 3 ints per triangle t: the triangle across its edge (v_c, v_c+1). The mesh is closed and
 * consistently oriented, so that triangle holds the edge the other way round. */
static int *edge_neighbours(const fbf_mesh *m)
{
    const size_t count = 3 * (size_t)m->triangle_count;
    directed_edge *e = malloc(count * sizeof *e);
    int *nb = malloc(count * sizeof *nb);
    size_t j;
    ck_assert(e && nb);
    for (j = 0; j < count; j++) {
        e[j].from = m->triangles[j];
        e[j].to = m->triangles[j % 3 == 2 ? j - 2 : j + 1];
        e[j].triangle = (int)(j / 3);
    }
    qsort(e, count, sizeof *e, edge_cmp);
    for (j = 0; j < count; j++) {
        directed_edge key;
        const directed_edge *hit;
        key.from = m->triangles[j % 3 == 2 ? j - 2 : j + 1];
        key.to = m->triangles[j];
        key.triangle = 0;
        hit = bsearch(&key, e, count, sizeof *e, edge_cmp);
        ck_assert_ptr_nonnull(hit);
        nb[j] = hit->triangle;
    }
    free(e);
    return nb;
}

static void unit_normal(const double *x, const int *tri, double n[3])
{
    const double *a = x + 3 * tri[0], *b = x + 3 * tri[1], *c = x + 3 * tri[2];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double len;
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len == 0.0) return; /* a collapsed triangle keeps the zero normal: counts as inverted */
    n[0] /= len;
    n[1] /= len;
    n[2] /= len;
}

/* An independent test for a shape that is no longer a body: the first triangle whose unit
 * normal has no positive dot product with the sum of its three edge neighbours' unit normals
 * (folded over or turned inside out), else -1. */
static int first_inverted_triangle(const double *x, const fbf_mesh *m)
{
    int *nb = edge_neighbours(m);
    double *n = new_xyz(m->triangle_count);
    int t, c, found = -1;
    for (t = 0; t < m->triangle_count; t++) unit_normal(x, m->triangles + 3 * t, n + 3 * t);
    for (t = 0; t < m->triangle_count && found < 0; t++) {
        double sum[3] = {0.0, 0.0, 0.0};
        for (c = 0; c < 3; c++) {
            sum[0] += n[3 * nb[3 * t + c]];
            sum[1] += n[3 * nb[3 * t + c] + 1];
            sum[2] += n[3 * nb[3 * t + c] + 2];
        }
        if (!(n[3 * t] * sum[0] + n[3 * t + 1] * sum[1] + n[3 * t + 2] * sum[2] > 0.0)) found = t;
    }
    free(nb);
    free(n);
    return found;
}

/* The volume of b, by the library and by this file, equals target to 1e-12 of it. */
static void assert_volume(const fbf_body *b, const fbf_mesh *m, double target, const char *what)
{
    double *x = positions_of(b);
    const double v = fbf_body_volume(b), mine = enclosed_volume(x, m);
    ck_assert_msg(fabs(v - target) <= 1e-12 * target, "%s: V - V0 = %g of V0 %.17g", what,
                  (v - target) / target, target);
    ck_assert_msg(fabs(mine - v) <= 1e-13 * target, "%s: the library's V %.17g, this file's %.17g",
                  what, v, mine);
    free(x);
}

/* A body after a successful step: the volume is the target and no triangle is inverted. */
static void assert_valid_body(const fbf_body *b, const fbf_mesh *m, const char *what)
{
    double *x = positions_of(b);
    const int t = first_inverted_triangle(x, m);
    assert_volume(b, m, fbf_body_rest_volume(b), what);
    ck_assert_msg(t < 0, "%s: triangle %d inverted (status OK)", what, t);
    free(x);
}

#define PI 3.14159265358979323846

/* Triangle t's height over its longest edge, as a fraction of that edge (equilateral: 0.87). */
static double triangle_quality(const double *x, const int *tri)
{
    double longest = 0.0, n[3], len;
    const double *a = x + 3 * tri[0], *b = x + 3 * tri[1], *c = x + 3 * tri[2];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double w[3] = {c[0] - b[0], c[1] - b[1], c[2] - b[2]};
    longest = fmax(fmax(u[0] * u[0] + u[1] * u[1] + u[2] * u[2],
                        v[0] * v[0] + v[1] * v[1] + v[2] * v[2]),
                   w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]); /* twice the area */
    return len / longest;
}

/* The bending angle across the edge (a, b) from unit normal nt to nj. */
static double bending_angle(const double *x, int a, int b, const double *nt, const double *nj)
{
    const double e[3] = {x[3 * b] - x[3 * a], x[3 * b + 1] - x[3 * a + 1],
                         x[3 * b + 2] - x[3 * a + 2]};
    const double c[3] = {nt[1] * nj[2] - nt[2] * nj[1], nt[2] * nj[0] - nt[0] * nj[2],
                         nt[0] * nj[1] - nt[1] * nj[0]};
    return atan2((c[0] * e[0] + c[1] * e[1] + c[2] * e[2]) /
                     sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]),
                 nt[0] * nj[0] + nt[1] * nj[1] + nt[2] * nj[2]);
}

/* Against the rest shape x0, for a shape x one increment from it (step_checks.h, by this file's
 * own geometry): no triangle of fair rest shape (quality >= 0.05) turned over, and no two
 * neighbours of fair shape (quality >= 0.25) folded through each other (their bending angle,
 * taken the short way from rest, past 180 degrees). How many slivers turned over: *slivers. */
static void assert_no_fold_from_rest(const double *x0, const double *x, const fbf_mesh *m,
                                     int *slivers, const char *what)
{
    const int T = m->triangle_count;
    int *nb = edge_neighbours(m);
    double *n0 = new_xyz(T), *n = new_xyz(T);
    int t, c;
    *slivers = 0;
    for (t = 0; t < T; t++) {
        unit_normal(x0, m->triangles + 3 * t, n0 + 3 * t);
        unit_normal(x, m->triangles + 3 * t, n + 3 * t);
    }
    for (t = 0; t < T; t++) {
        const int *tri = m->triangles + 3 * t;
        const double q = triangle_quality(x0, tri);
        const double turn = n[3 * t] * n0[3 * t] + n[3 * t + 1] * n0[3 * t + 1] +
                            n[3 * t + 2] * n0[3 * t + 2];
        if (!(turn > 0.0)) {
            ck_assert_msg(q < 0.05, "%s: triangle %d (quality %.3g at rest) turned over", what,
                          t, q);
            ++*slivers;
        }
        for (c = 0; c < 3; c++) {
            const int j = nb[3 * t + c], a = tri[c], b = tri[(c + 1) % 3];
            double b0, b1, d;
            if (j < t || q < 0.25 || triangle_quality(x0, m->triangles + 3 * j) < 0.25) continue;
            b0 = bending_angle(x0, a, b, n0 + 3 * t, n0 + 3 * j);
            b1 = bending_angle(x, a, b, n + 3 * t, n + 3 * j);
            d = b1 - b0;
            d = d > PI ? d - 2 * PI : d < -PI ? d + 2 * PI : d;
            ck_assert_msg(fabs(b0 + d) < PI, "%s: triangles %d and %d folded through each "
                          "other (%.1f degrees at rest, %.1f now)", what, t, j, b0 * 180 / PI,
                          (b0 + d) * 180 / PI);
        }
    }
    free(nb);
    free(n0);
    free(n);
}

/* ---------------------------------------------------------------------------------------------
 * 1. Exact volume.
 */

typedef void (*fix_fn)(fbf_body *b, const fbf_mesh *m);

/* Pins item 1: gravity -g z taken in `calls` steps of one increment (the target raised each
 * call) keeps |V - V0| <= 1e-12 V0 after every increment, V0 = fbf_body_rest_volume = the
 * volume at create, and the load really deforms the body. */
static void volume_held(const fbf_mesh *m, const fbf_body_def *def, fix_fn fix, int calls,
                        double g, const char *what)
{
    fbf_body *b = create(def);
    const double v0 = fbf_body_volume(b);
    char label[160];
    int k;
    fix(b, m);
    ck_assert_msg(fabs(fbf_body_rest_volume(b) - v0) <= 1e-15 * v0, "%s: rest volume %.17g, "
                  "volume at create %.17g", what, fbf_body_rest_volume(b), v0);
    for (k = 1; k <= calls; k++) {
        fbf_status st;
        set_gravity(b, -g * k / calls);
        st = fbf_body_step(b, 1);
        snprintf(label, sizeof label, "%s, call %d of %d", what, k, calls);
        ck_assert_msg(st == FBF_OK, "%s: %s (%s)", label, fbf_status_string(st),
                      fbf_body_last_error(b));
        assert_volume(b, m, v0, label);
    }
    ck_assert_msg(max_displacement(b, m) > 1e-2, "%s: |u| = %g", what, max_displacement(b, m));
    fbf_body_destroy(b);
}

typedef int (*skip_fn)(fbf_mode mode, fbf_solver solver, fbf_bc bc);

/* volume_held for both modes, every solver this build has and both boundary conditions,
 * except the combinations skip names. */
static void volume_held_everywhere(const char *name, const fbf_mesh *m, fbf_body_def def,
                                   fix_fn fix, double g, skip_fn skip)
{
    static const fbf_mode modes[2] = {FBF_MODE_LINEAR, FBF_MODE_NONLINEAR};
    static const fbf_bc bcs[2] = {FBF_BC_ELIMINATE, FBF_BC_PENALTY};
    char what[128];
    int i, s, c;
    for (i = 0; i < 2; i++)
        for (s = 0; s < 4; s++)
            for (c = 0; c < 2; c++) {
                if (!test_solver_or_skip(all_solvers[s])) continue;
                if (skip && skip(modes[i], all_solvers[s], bcs[c])) continue;
                def.mode = modes[i];
                def.solver = all_solvers[s];
                def.bc = bcs[c];
                snprintf(what, sizeof what, "%s, %s, %s, %s", name,
                         i ? "nonlinear" : "linear", fbf_solver_name(all_solvers[s]),
                         c ? "penalty" : "eliminate");
                volume_held(m, &def, fix, 10, g, what);
            }
}

/* The sphere also under Euler stepping: the volume Newton does not rely on the corrector. */
START_TEST(exact_volume_sphere)
{
    fbf_mesh m;
    fbf_body_def def;
    sphere_mesh(&m);
    def = sphere_def(&m, FBF_MODE_LINEAR);
    volume_held_everywhere("sphere", &m, def, fix_cap, 10.0, NULL);
    def.stepping = FBF_STEPPING_EULER;
    volume_held_everywhere("sphere, Euler", &m, def, fix_cap, 10.0, NULL);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(exact_volume_culled_torus)
{
    fbf_mesh m;
    ck_assert_int_eq(fbf_mesh_torus(1.0, 0.3, 24, 8, NULL, &m), FBF_OK);
    volume_held_everywhere("torus", &m, culled_def(&m, FBF_MODE_LINEAR), fix_top, 10.0, NULL);
    fbf_mesh_free(&m);
}
END_TEST

/* liver2 (1170 vertices, 0.4-0.6 s of culling per body) runs a subset, for time (the suite also
 * runs under ASan, 15-20x slower): one factorization of its 3511-row system takes 1.1 s with
 * DENSE_LU and 4-12 s with SPARSE_LU (KLU on a nearly dense matrix; measured on this 2-core
 * machine), and nonlinear mode factors 20 times. Kept: BLOCK in both modes with elimination,
 * SPARSE in nonlinear mode with the penalty; every other path is covered on the sphere and the
 * culled torus. g = 5: at 10 linear mode (the rest shape's stiffness) folds triangle 738 at the
 * 10th increment (its normal's dot with its neighbours' falls 2.9, 1.5 at the 7th, 0.38 at the
 * 9th), and FBF_E_DIVERGED reports it. */
static int liver_skip(fbf_mode mode, fbf_solver solver, fbf_bc bc)
{
    if (solver == FBF_SOLVER_BLOCK) return bc != FBF_BC_ELIMINATE;
    if (solver == FBF_SOLVER_SPARSE) return mode != FBF_MODE_NONLINEAR || bc != FBF_BC_PENALTY;
    return 1;
}

START_TEST(exact_volume_liver2)
{
    fbf_mesh m;
    load_mesh("liver2.obj", &m);
    volume_held_everywhere("liver2", &m, culled_def(&m, FBF_MODE_LINEAR), fix_top, 5.0,
                           liver_skip);
    fbf_mesh_free(&m);
}
END_TEST

/* Pins the volume Newton's rounding floor: the sphere moved to 1e6 (world coordinates) cannot be
 * held to 1e-12 V0 (one unit in the last place of a coordinate moves V by 1e-10 x the area), yet
 * the step succeeds, the volume is held to that rounding, and the displacements agree with the
 * sphere at the origin to the same rounding. */
START_TEST(exact_volume_far_from_origin)
{
    fbf_mesh m, far;
    double *xyz, *u0, *u, worst = 0.0, scale = 0.0, v0;
    fbf_body *b;
    fbf_body_def def;
    int k, n;
    sphere_mesh(&m);
    n = 3 * m.vertex_count;
    def = sphere_def(&m, FBF_MODE_LINEAR);
    b = sphere_body(&m, &def);
    set_gravity(b, -10.0);
    step_ok(b, 10);
    u0 = new_xyz(m.vertex_count);
    fbf_body_get_displacements(b, u0);
    fbf_body_destroy(b);
    xyz = new_xyz(m.vertex_count);
    for (k = 0; k < n; k++) xyz[k] = m.positions[k] + 1e6;
    far = m;
    far.positions = xyz;
    def = sphere_def(&far, FBF_MODE_LINEAR);
    b = create(&def);
    ck_assert_int_eq(test_fix_z_at_least(b, &far, 1e6 + 0.8 - 1e-9), FBF_OK);
    v0 = fbf_body_rest_volume(b);
    set_gravity(b, -10.0);
    step_ok(b, 10);
    ck_assert_double_le(fabs(fbf_body_volume(b) - v0), 1e-8 * v0);
    u = new_xyz(m.vertex_count);
    fbf_body_get_displacements(b, u);
    for (k = 0; k < n; k++) {
        worst = fmax(worst, fabs(u[k] - u0[k]));
        scale = fmax(scale, fabs(u0[k]));
    }
    ck_assert_double_le(worst, 1e-6 * scale);
    fbf_body_destroy(b);
    free(xyz);
    free(u0);
    free(u);
    fbf_mesh_free(&m);
}
END_TEST

/* Pins that the exact-volume tests are not vacuous: the paper's linearised row alone lets the
 * linear sphere's volume drift by more than 1e-3 of V0 in 10 increments, with either stepping. */
START_TEST(paper_volume_drifts)
{
    static const fbf_stepping steppings[2] = {FBF_STEPPING_MIDPOINT, FBF_STEPPING_EULER};
    fbf_mesh m;
    int k;
    sphere_mesh(&m);
    for (k = 0; k < 2; k++) {
        fbf_body_def def = sphere_def(&m, FBF_MODE_LINEAR);
        fbf_body *b;
        double v0, drift;
        def.volume = FBF_VOLUME_PAPER;
        def.stepping = steppings[k];
        b = sphere_body(&m, &def);
        v0 = fbf_body_volume(b);
        set_gravity(b, -10.0);
        step_ok(b, 10);
        drift = fabs(fbf_body_volume(b) - v0) / v0;
        ck_assert_msg(drift > 1e-3, "stepping %d: |dV| / V0 = %g", k, drift);
        fbf_body_destroy(b);
    }
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * 2. Orders.
 */

/* The sphere's positions after g 0 -> -10 z in one step of n increments. */
static void sphere_run(const fbf_mesh *m, fbf_mode mode, fbf_stepping stepping, int n, double *x)
{
    fbf_body_def def = sphere_def(m, mode);
    fbf_body *b;
    def.stepping = stepping;
    b = sphere_body(m, &def);
    set_gravity(b, -10.0);
    step_ok(b, n);
    ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
    fbf_body_destroy(b);
}

/* error(n) = the largest vertex distance to ref after n increments; asserts error(n) / error(2n)
 * >= ratio for n = 8, 16, 32. */
static void assert_order(const fbf_mesh *m, fbf_mode mode, fbf_stepping stepping,
                         const double *ref, double ratio)
{
    static const int ns[4] = {8, 16, 32, 64};
    double *x = new_xyz(m->vertex_count), err[4];
    int i;
    for (i = 0; i < 4; i++) {
        sphere_run(m, mode, stepping, ns[i], x);
        err[i] = max_vertex_distance(x, ref, m->vertex_count);
    }
    for (i = 0; i < 3; i++)
        ck_assert_msg(err[i] >= ratio * err[i + 1], "mode %d, stepping %d: error(%d) = %g, "
                      "error(%d) = %g, ratio %g < %g", mode, stepping, ns[i], err[i], ns[i + 1],
                      err[i + 1], err[i] / err[i + 1], ratio);
    free(x);
}

/* Pins item 3: against one step of 1024 increments of the same scheme, Euler's error falls by
 * >= 1.7 and midpoint's by >= 3.2 per doubling of the increments (first and second order).
 * Linear mode's midpoint scheme takes its loads on the rest shape (issue 20): its result does
 * not depend on the increments at all (within 1e-13 of the radius from 8 to 1024). */
static void orders(fbf_mode mode)
{
    static const fbf_stepping schemes[2] = {FBF_STEPPING_EULER, FBF_STEPPING_MIDPOINT};
    fbf_mesh m;
    double *ref, *x;
    int k, n;
    sphere_mesh(&m);
    ref = new_xyz(m.vertex_count);
    x = new_xyz(m.vertex_count);
    for (k = 0; k < 2; k++) {
        sphere_run(&m, mode, schemes[k], 1024, ref);
        if (mode == FBF_MODE_NONLINEAR || schemes[k] == FBF_STEPPING_EULER) {
            assert_order(&m, mode, schemes[k], ref, k == 0 ? 1.7 : 3.2);
            continue;
        }
        for (n = 1; n <= 64; n *= 4) {
            sphere_run(&m, mode, schemes[k], n, x);
            ck_assert_msg(max_vertex_distance(x, ref, m.vertex_count) <= 1e-13,
                          "linear midpoint: %d increments %g from 1024", n,
                          max_vertex_distance(x, ref, m.vertex_count));
        }
    }
    free(ref);
    free(x);
    fbf_mesh_free(&m);
}

START_TEST(orders_linear)
{
    orders(FBF_MODE_LINEAR);
}
END_TEST

START_TEST(orders_nonlinear)
{
    orders(FBF_MODE_NONLINEAR);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * 3. FBF_E_DIVERGED or a valid body.
 *
 * The cases, loaded as it loaded them, must either refuse with FBF_E_DIVERGED (the body
 * as it was) or give a valid body, with or without a tolerance. With tolerance 1e-3 they do not
 * succeed: each is a load the model cannot hold (measured: the sphere takes -5 (1, 1, 1) with
 * |u| = 3.6 but not -7.5; ball.obj with gamma = 0 folds between g = 0.6 and 0.8 in either mode;
 * the dragged liver2 vertex takes 0.1 but folds its own triangles at 0.2), and the adaptive
 * step refuses them after halving down to 1/max_increments. What a tolerance must reach is
 * pinned on loads the model holds and one plain increment does not (sphere, linear ball).
 */

typedef enum outcome { MAY_DIVERGE, MUST_SUCCEED } outcome;

/* max_increments of the runs with a tolerance: halving stops at 1/1000 of a step. */
#define TOLERANT_MAX_INCREMENTS 1000

static void set_tolerance(fbf_body_def *def, double tolerance)
{
    def->tolerance = tolerance;
    if (tolerance > 0.0) def->max_increments = TOLERANT_MAX_INCREMENTS;
}

/* One step of one increment: FBF_E_DIVERGED with the state hash unchanged and a message (when
 * want allows it), or FBF_OK with a valid body. Returns 0 when it diverged (the case stops). */
static int step_checked(fbf_body *b, const fbf_mesh *m, outcome want, const char *what)
{
    const uint64_t before = fbf_body_state_hash(b);
    const fbf_status st = fbf_body_step(b, 1);
    if (want == MAY_DIVERGE && st == FBF_E_DIVERGED) {
        ck_assert_msg(fbf_body_state_hash(b) == before, "%s: diverged, state changed", what);
        ck_assert_msg(fbf_body_last_error(b)[0] != '\0', "%s: diverged, no message", what);
        return 0;
    }
    ck_assert_msg(st == FBF_OK, "%s: %s (%s)", what, fbf_status_string(st),
                  fbf_body_last_error(b));
    assert_valid_body(b, m, what);
    return 1;
}

/* Case (a): the nonlinear sphere under gravity (the paper's case: it must work), then
 * -force (1, 1, 1) on its lowest vertex, raised over `calls` steps of one increment (at 300 in
 * 10 it ran off to |u| = 9.3e5 with 358 faces inverted, status OK). */
static void sphere_force_case(double force, int calls, double tolerance, outcome want)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    char what[96];
    int v, k;
    sphere_mesh(&m);
    def = sphere_def(&m, FBF_MODE_NONLINEAR);
    set_tolerance(&def, tolerance);
    b = sphere_body(&m, &def);
    v = lowest_vertex(&m);
    set_gravity(b, -10.0);
    step_ok(b, 10);
    assert_valid_body(b, &m, "sphere under gravity");
    for (k = 1; k <= calls; k++) {
        const double f = -force * k / calls, fv[3] = {f, f, f};
        ck_assert_int_eq(fbf_body_set_force(b, v, fv), FBF_OK);
        snprintf(what, sizeof what, "sphere, force %g, tolerance %g, call %d", f, tolerance, k);
        if (!step_checked(b, &m, want, what)) break;
    }
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}

/* Case (b): ball.obj with gamma = 0, Y = 3, hung by its top, gravity -g z over `calls` steps of
 * one increment (at 10 in 5, P = -1.06e38, V = 6.6e116, status OK). */
static void ball_case(fbf_mode mode, double g, int calls, double tolerance, outcome want)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    char what[96];
    int k;
    load_mesh("ball.obj", &m);
    def = test_def_for_mesh(&m);
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 0.0;
    def.mode = mode;
    set_tolerance(&def, tolerance);
    b = create(&def);
    fix_top(b, &m);
    for (k = 1; k <= calls; k++) {
        set_gravity(b, -g * k / calls);
        snprintf(what, sizeof what, "ball, mode %d, g %g, tolerance %g, call %d", mode,
                 g * k / calls, tolerance, k);
        if (!step_checked(b, &m, want, what)) break;
    }
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}

/* Case (c): nonlinear liver2 (culled, hung by its top) with a force of the given magnitude on
 * its lowest vertex, turned by pi/20 a frame in the xy plane over 20 frames of one increment
 * (at 1 it ran off to (-2673, -6687, -18), every step OK). */
static void liver_drag_case(double magnitude, double tolerance, outcome want)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    char what[96];
    int v, k;
    load_mesh("liver2.obj", &m);
    def = culled_def(&m, FBF_MODE_NONLINEAR);
    set_tolerance(&def, tolerance);
    b = create(&def);
    fix_top(b, &m);
    v = lowest_vertex(&m);
    for (k = 1; k <= 20; k++) {
        const double angle = 3.14159265358979323846 * k / 20.0;
        const double f[3] = {magnitude * cos(angle), magnitude * sin(angle), 0.0};
        ck_assert_int_eq(fbf_body_set_force(b, v, f), FBF_OK);
        snprintf(what, sizeof what, "liver2 drag %g, tolerance %g, frame %d", magnitude,
                 tolerance, k);
        if (!step_checked(b, &m, want, what)) break;
    }
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}

/* Pins item 5: the cases that used to end as no body with status OK now refuse with
 * FBF_E_DIVERGED and the body as it was, or give a valid body; a tolerance never turns them
 * into an invalid body either. */
START_TEST(sphere_force_diverges_or_stays_valid)
{
    sphere_force_case(300.0, 10, 0.0, MAY_DIVERGE);
    sphere_force_case(300.0, 10, 1e-3, MAY_DIVERGE);
}
END_TEST

START_TEST(ball_diverges_or_stays_valid)
{
    ball_case(FBF_MODE_LINEAR, 10.0, 5, 0.0, MAY_DIVERGE);
    ball_case(FBF_MODE_NONLINEAR, 10.0, 5, 0.0, MAY_DIVERGE);
    ball_case(FBF_MODE_LINEAR, 10.0, 5, 1e-3, MAY_DIVERGE);
    ball_case(FBF_MODE_NONLINEAR, 10.0, 5, 1e-3, MAY_DIVERGE);
}
END_TEST

START_TEST(liver_drag_diverges_or_stays_valid)
{
    liver_drag_case(1.0, 0.0, MAY_DIVERGE);
    liver_drag_case(1.0, 1e-3, MAY_DIVERGE);
}
END_TEST

/* Pins items 4 and 5 together: with tolerance 1e-3 a load the model holds succeeds with no
 * inverted triangle and V = V0, where one plain increment inverts a triangle (measured: the
 * sphere at -5 (1, 1, 1), the linear ball at g = 0.6; the nonlinear ball and the drag at 0.1
 * also succeed plainly). */
START_TEST(held_loads_succeed_with_a_tolerance)
{
    sphere_force_case(5.0, 1, 1e-3, MUST_SUCCEED);
    ball_case(FBF_MODE_LINEAR, 0.6, 1, 1e-3, MUST_SUCCEED);
    ball_case(FBF_MODE_NONLINEAR, 0.6, 1, 1e-3, MUST_SUCCEED);
    liver_drag_case(0.1, 1e-3, MUST_SUCCEED);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * 4. Target volume.
 */

/* A bad target is refused with a message, and changes nothing. */
static void bad_volume_refused(fbf_body *b, double volume)
{
    const uint64_t hash = fbf_body_state_hash(b);
    const fbf_status st = fbf_body_set_volume(b, volume);
    ck_assert_msg(st == FBF_E_INVALID_ARGUMENT || st == FBF_E_NOT_FINITE, "volume %g: %s",
                  volume, fbf_status_string(st));
    ck_assert_msg(fbf_body_last_error(b)[0] != '\0', "volume %g: no message", volume);
    ck_assert_uint_eq(fbf_body_state_hash(b), hash);
}

/* Pins item 2 in mode: the sphere at rest reaches 1.1 V0 over one step to 1e-12 with a higher
 * pressure, ignores bad targets (the next step still reaches 1.1 V0), and comes back to V0 and
 * its rest shape (measured: 4e-16 linear, 1.3e-9 nonlinear, of the inflated 0.069). */
static void set_volume_and_back(fbf_mode mode)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    double v0, p0, inflated;
    sphere_mesh(&m);
    def = sphere_def(&m, mode);
    b = sphere_body(&m, &def);
    v0 = fbf_body_rest_volume(b);
    p0 = fbf_body_pressure(b);
    ck_assert_int_eq(fbf_body_set_volume(b, 1.1 * v0), FBF_OK);
    bad_volume_refused(b, 0.0);
    bad_volume_refused(b, -v0);
    bad_volume_refused(b, NAN);
    bad_volume_refused(b, INFINITY);
    bad_volume_refused(b, -INFINITY);
    step_ok(b, 5);
    assert_volume(b, &m, 1.1 * v0, "inflated");
    ck_assert_double_gt(fbf_body_pressure(b), p0);
    inflated = max_displacement(b, &m);
    ck_assert_double_gt(inflated, 1e-2);
    ck_assert_double_eq(fbf_body_rest_volume(b), v0);
    ck_assert_int_eq(fbf_body_set_volume(b, v0), FBF_OK);
    step_ok(b, 5);
    assert_volume(b, &m, v0, "deflated");
    ck_assert_msg(max_displacement(b, &m) < 1e-6 * inflated, "back: |u| = %g, inflated %g",
                  max_displacement(b, &m), inflated);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}

START_TEST(set_volume_reaches_target_and_back)
{
    set_volume_and_back(FBF_MODE_LINEAR);
    set_volume_and_back(FBF_MODE_NONLINEAR);
}
END_TEST

/* Pins item 2's edges: fbf_body_reset returns the target to the rest volume (a step after it
 * stays at rest), and NULL is refused (NaN for the rest volume). */
/* Pins the fuzzer's finding (tests/fuzz/corpus/api/crash-volume-*.bin): a target far below the
 * volume is reached to 1e-12 of itself, not of the volume before, and volume_error says so (the
 * last increment aimed at applied + 1 (target - applied), and the Newton's rounding floor used
 * the area before the shrink). */
START_TEST(set_volume_far_below)
{
    static const double factors[3] = {1e-6, 0x1p-40 / (4.0 / 3.0), 1e-3};
    fbf_mesh m;
    int k;
    ck_assert_int_eq(fbf_mesh_octahedron(1.0, NULL, &m), FBF_OK);
    for (k = 0; k < 3; k++) {
        fbf_body_def def = test_def_for_mesh(&m);
        fbf_body *b = create(&def);
        double t;
        fbf_step_stats st;
        ck_assert_int_eq(fbf_body_fix(b, 0, FBF_AXIS_ALL), FBF_OK);
        t = factors[k] * fbf_body_rest_volume(b);
        ck_assert_int_eq(fbf_body_set_volume(b, t), FBF_OK);
        if (fbf_body_step(b, 1) == FBF_OK) {
            ck_assert_int_eq(fbf_body_get_stats(b, &st), FBF_OK);
            ck_assert_double_le(fabs(fbf_body_volume(b) - t), 2e-12 * t);
            ck_assert_double_eq_tol(st.volume_error, (fbf_body_volume(b) - t) / t, 1e-15);
        } else {
            ck_assert_int_eq(fbf_body_get_stats(b, &st), FBF_OK);
            ck_assert_msg(isfinite(st.volume_error), "volume_error %g", st.volume_error);
        }
        fbf_body_destroy(b);
    }
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(set_volume_reset_and_null)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    double v0, *rest, *x;
    sphere_mesh(&m);
    def = sphere_def(&m, FBF_MODE_LINEAR);
    b = sphere_body(&m, &def);
    v0 = fbf_body_rest_volume(b);
    rest = positions_of(b);
    ck_assert_int_eq(fbf_body_set_volume(b, 1.2 * v0), FBF_OK);
    step_ok(b, 2);
    assert_volume(b, &m, 1.2 * v0, "inflated");
    ck_assert_int_eq(fbf_body_reset(b), FBF_OK);
    assert_volume(b, &m, v0, "reset");
    step_ok(b, 1);
    assert_volume(b, &m, v0, "a step after reset");
    x = positions_of(b);
    ck_assert_double_le(max_vertex_distance(x, rest, m.vertex_count), 1e-12);
    ck_assert_int_eq(fbf_body_set_volume(NULL, 1.0), FBF_E_INVALID_ARGUMENT);
    ck_assert(isnan(fbf_body_rest_volume(NULL)));
    free(x);
    free(rest);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * 5. Unit invariance.
 */

/* The sphere with Y = gamma = 3 s, rho = 1, g = 10 s (the same sag for every s) after 10
 * increments: its status and displacements into u. */
static fbf_status scaled_sphere(const fbf_mesh *m, fbf_mode mode, fbf_bc bc, double s,
                                double *u, double *cap)
{
    fbf_body_def def = sphere_def(m, mode);
    fbf_body *b;
    fbf_status st;
    def.young[0] = def.young[1] = def.young[2] = 3.0 * s;
    def.surface_tension = 3.0 * s;
    def.bc = bc;
    b = sphere_body(m, &def);
    set_gravity(b, -10.0 * s);
    st = fbf_body_step(b, 10);
    if (st == FBF_OK) {
        ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
        *cap = max_displacement_above(b, m, 0.8 - 1e-9);
    }
    fbf_body_destroy(b);
    return st;
}

static double max_abs(const double *a, int n)
{
    double worst = 0.0;
    int i;
    for (i = 0; i < n; i++) worst = fmax(worst, fabs(a[i]));
    return worst;
}

/* Pins item 7: with the default boundary condition the displacements at s = 1e3, 1e6, 1e9
 * equal those at s = 1 to 1e-9 of the largest, in both modes. */
static void same_in_every_unit(const fbf_mesh *m, fbf_mode mode)
{
    static const double scales[3] = {1e3, 1e6, 1e9};
    double *ref = new_xyz(m->vertex_count), *u = new_xyz(m->vertex_count), cap, scale, diff;
    int k, i;
    ck_assert_int_eq(scaled_sphere(m, mode, fbf_default_body_def().bc, 1.0, ref, &cap), FBF_OK);
    scale = max_abs(ref, 3 * m->vertex_count);
    ck_assert_double_gt(scale, 0.1);
    ck_assert_double_eq(cap, 0.0); /* eliminated: the cap does not move at all */
    for (k = 0; k < 3; k++) {
        ck_assert_int_eq(scaled_sphere(m, mode, fbf_default_body_def().bc, scales[k], u, &cap),
                         FBF_OK);
        for (i = 0; i < 3 * m->vertex_count; i++) u[i] -= ref[i];
        diff = max_abs(u, 3 * m->vertex_count);
        ck_assert_msg(diff <= 1e-9 * scale, "mode %d, s = %g: max |u - u(s=1)| = %g of %g", mode,
                      scales[k], diff, scale);
    }
    free(ref);
    free(u);
}

START_TEST(displacements_do_not_depend_on_units)
{
    fbf_mesh m;
    sphere_mesh(&m);
    same_in_every_unit(&m, FBF_MODE_LINEAR);
    same_in_every_unit(&m, FBF_MODE_NONLINEAR);
    fbf_mesh_free(&m);
}
END_TEST

/* Documents why the default changed: the paper's absolute 1e9 penalty at s = 1e9 either fails
 * the step or lets the fixed cap move by more than 1e-6 of the sag. */
START_TEST(absolute_penalty_depends_on_units)
{
    fbf_mesh m;
    double *u, cap = 0.0, sag;
    fbf_status st;
    sphere_mesh(&m);
    u = new_xyz(m.vertex_count);
    ck_assert_int_eq(fbf_default_body_def().bc, FBF_BC_ELIMINATE);
    ck_assert_int_eq(scaled_sphere(&m, FBF_MODE_LINEAR, FBF_BC_ELIMINATE, 1.0, u, &cap), FBF_OK);
    sag = max_abs(u, 3 * m.vertex_count);
    st = scaled_sphere(&m, FBF_MODE_LINEAR, FBF_BC_PENALTY, 1e9, u, &cap);
    ck_assert_msg(st != FBF_OK || cap > 1e-6 * sag, "penalty at s = 1e9: OK, cap moved %g of "
                  "sag %g", cap, sag);
    free(u);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * 6. Statistics.
 */

static fbf_step_stats stats_of(const fbf_body *b)
{
    fbf_step_stats s;
    ck_assert_int_eq(fbf_body_get_stats(b, &s), FBF_OK);
    return s;
}

/* Pins item 6 in linear Euler mode: 10 increments, none rejected, one factorization in the
 * first step and none in the next, no error estimate, the volume to 1e-12 by at least one
 * Newton iteration per increment. */
START_TEST(stats_linear_euler)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    fbf_step_stats s;
    sphere_mesh(&m);
    def = sphere_def(&m, FBF_MODE_LINEAR);
    def.stepping = FBF_STEPPING_EULER;
    b = sphere_body(&m, &def);
    set_gravity(b, -10.0);
    step_ok(b, 10);
    s = stats_of(b);
    ck_assert_int_eq(s.increments, 10);
    ck_assert_int_eq(s.rejected, 0);
    ck_assert_int_eq(s.refactorizations, 1);
    ck_assert_double_eq(s.max_error, 0.0);
    ck_assert_double_le(fabs(s.volume_error), 1e-12);
    ck_assert_int_ge(s.volume_iterations, 10);
    set_gravity(b, -5.0); /* half unloaded: the rest shape's factor again */
    step_ok(b, 10);
    s = stats_of(b);
    ck_assert_int_eq(s.increments, 10);
    ck_assert_int_eq(s.refactorizations, 0);
    ck_assert_double_le(fabs(s.volume_error), 1e-12);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Pins item 6 in nonlinear midpoint mode: predictor and corrector each factor (20 in 10
 * increments) when the step refactors every increment (refactor_iterations = 0), an error
 * estimate is computed, Newton runs every increment. */
START_TEST(stats_nonlinear_midpoint)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    fbf_step_stats s;
    sphere_mesh(&m);
    def = sphere_def(&m, FBF_MODE_NONLINEAR);
    def.refactor_iterations = 0;
    b = sphere_body(&m, &def);
    set_gravity(b, -10.0);
    step_ok(b, 10);
    s = stats_of(b);
    ck_assert_int_eq(s.increments, 10);
    ck_assert_int_eq(s.rejected, 0);
    ck_assert_int_eq(s.refactorizations, 20);
    ck_assert_double_gt(s.max_error, 0.0);
    ck_assert_int_ge(s.volume_iterations, 10);
    ck_assert_double_le(fabs(s.volume_error), 1e-12);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Pins item 4's bookkeeping: one increment of the gravity load with tolerance 1e-6 must be
 * halved (rejected > 0, more than one increment taken) and every accepted estimate is within
 * the tolerance. */
START_TEST(stats_count_rejected_increments)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    fbf_step_stats s;
    sphere_mesh(&m);
    def = sphere_def(&m, FBF_MODE_LINEAR);
    def.stepping = FBF_STEPPING_EULER; /* the paper's loads on the current shape */
    def.tolerance = 1e-6;
    b = sphere_body(&m, &def);
    set_gravity(b, -10.0);
    step_ok(b, 1);
    s = stats_of(b);
    ck_assert_int_gt(s.rejected, 0);
    ck_assert_int_gt(s.increments, 1);
    ck_assert_double_gt(s.max_error, 0.0);
    ck_assert_double_le(s.max_error, 1e-6);
    ck_assert_double_le(fabs(s.volume_error), 1e-12);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Pins the sized read-out: the library writes min(size, its sizeof) bytes of the stats, zeroes
 * the fields a larger (newer) struct has beyond its own, writes nothing past size, and refuses
 * NULL and size 0. */
static void assert_stats_sized(const fbf_body *b, const fbf_step_stats *full, size_t size)
{
    fbf_step_stats area[2];
    const unsigned char *bytes = (const unsigned char *)area;
    const size_t copied = size < sizeof *full ? size : sizeof *full;
    size_t j;
    memset(area, 0xA5, sizeof area);
    ck_assert_int_eq(fbf_body_get_stats_sized(b, area, size), FBF_OK);
    ck_assert_mem_eq(area, full, copied);
    for (j = copied; j < size; j++) ck_assert_uint_eq(bytes[j], 0);
    for (j = size; j < sizeof area; j++) ck_assert_uint_eq(bytes[j], 0xA5);
}

START_TEST(stats_sized_and_null)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    fbf_step_stats full;
    sphere_mesh(&m);
    def = sphere_def(&m, FBF_MODE_LINEAR);
    b = sphere_body(&m, &def);
    set_gravity(b, -10.0);
    step_ok(b, 3);
    full = stats_of(b);
    ck_assert_int_eq(full.increments, 3);
    assert_stats_sized(b, &full, offsetof(fbf_step_stats, volume_iterations));
    assert_stats_sized(b, &full, sizeof full);
    assert_stats_sized(b, &full, sizeof full + 8);
    ck_assert_int_eq(fbf_body_get_stats(NULL, &full), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_stats_sized(b, NULL, sizeof full), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_stats_sized(b, &full, 0), FBF_E_INVALID_ARGUMENT);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * 7. The displacement limit and the def's new fields.
 */

/* Pins item 5's limit: the sphere's gravity load in one increment moves the bottom by 0.9, far
 * beyond 1e-4 of its extent: FBF_E_DIVERGED, a message naming the vertex, the body as it was. */
START_TEST(max_increment_displacement_refuses)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    uint64_t hash;
    sphere_mesh(&m);
    def = sphere_def(&m, FBF_MODE_LINEAR);
    def.max_increment_displacement = 1e-4;
    b = sphere_body(&m, &def);
    set_gravity(b, -10.0);
    hash = fbf_body_state_hash(b);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_E_DIVERGED);
    ck_assert_msg(strstr(fbf_body_last_error(b), "vertex"), "%s", fbf_body_last_error(b));
    ck_assert_uint_eq(fbf_body_state_hash(b), hash);
    fbf_body_destroy(b);
    def.max_increment_displacement = INFINITY;
    b = sphere_body(&m, &def);
    set_gravity(b, -10.0);
    step_ok(b, 1);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* create refuses def with FBF_E_INVALID_ARGUMENT and a message naming field. */
static void refused_at_create(const fbf_body_def *def, const char *field)
{
    fbf_body *b = NULL;
    char err[256] = "";
    ck_assert_int_eq(fbf_body_create_ex(def, &b, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(b);
    ck_assert_msg(strstr(err, field), "%s: %s", field, err);
}

/* Pins the def's new fields: their defaults (exact volume, midpoint, no tolerance, limit 1,
 * the exact boundary condition), and that create refuses bad values. */
START_TEST(new_def_fields_defaults_and_checks)
{
    static const double bad_limits[3] = {0.0, -1.0, NAN}, bad_tolerances[3] = {-1e-3, NAN,
                                                                              -INFINITY};
    static const int bad_enums[3] = {2, 99, -1};
    fbf_mesh m;
    fbf_body_def def;
    int k;
    sphere_mesh(&m);
    def = sphere_def(&m, FBF_MODE_LINEAR);
    ck_assert_int_eq(def.volume, FBF_VOLUME_EXACT);
    ck_assert_int_eq(def.stepping, FBF_STEPPING_MIDPOINT);
    ck_assert_double_eq(def.tolerance, 0.0);
    ck_assert_double_eq(def.max_increment_displacement, 1.0);
    ck_assert_int_eq(def.bc, FBF_BC_ELIMINATE);
    for (k = 0; k < 3; k++) {
        fbf_body_def bad = def;
        bad.max_increment_displacement = bad_limits[k];
        refused_at_create(&bad, "max_increment_displacement");
        bad = def;
        bad.tolerance = bad_tolerances[k];
        refused_at_create(&bad, "tolerance");
        bad = def;
        bad.volume = (fbf_volume)bad_enums[k];
        refused_at_create(&bad, "volume");
        bad = def;
        bad.stepping = (fbf_stepping)bad_enums[k];
        refused_at_create(&bad, "stepping");
    }
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * 8. Adaptive increments.
 */

/* Pins item 4: with tolerance 1e-4 one asked-for increment becomes several, and the result is
 * closer to the 1024-increment reference than one plain increment. */
START_TEST(adaptive_beats_one_increment)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    double *ref, *plain, *x, e_plain, e_adaptive;
    sphere_mesh(&m);
    ref = new_xyz(m.vertex_count);
    plain = new_xyz(m.vertex_count);
    sphere_run(&m, FBF_MODE_LINEAR, FBF_STEPPING_EULER, 1024, ref);
    sphere_run(&m, FBF_MODE_LINEAR, FBF_STEPPING_EULER, 1, plain);
    def = sphere_def(&m, FBF_MODE_LINEAR);
    def.stepping = FBF_STEPPING_EULER; /* midpoint's linear mode is exact in one increment */
    def.tolerance = 1e-4;
    b = sphere_body(&m, &def);
    set_gravity(b, -10.0);
    step_ok(b, 1);
    ck_assert_int_gt(stats_of(b).increments, 1);
    x = positions_of(b);
    e_plain = max_vertex_distance(plain, ref, m.vertex_count);
    e_adaptive = max_vertex_distance(x, ref, m.vertex_count);
    ck_assert_msg(e_adaptive < e_plain, "adaptive %g, one increment %g", e_adaptive, e_plain);
    free(ref);
    free(plain);
    free(x);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Issue 20: real meshes with slivers on creases take a linear increment whose largest
 * displacement is 1 % and 3 % of the bounding-box diagonal (0.3.0-0.5.0: DIVERGED at 1 % on
 * triangle 1957 of liver-smooth, 5462 of cow, both near-folded at rest). Top 10 % fixed,
 * gravity -z scaled from a tiny load (linear: the displacement is linear in it). The result
 * is a body: volume kept, no fair triangle turned over, no fair neighbours folded through; at
 * 3 % liver-smooth's sliver 1957 does turn over in place, which the check lets it. */
static void takes_fractions_of_its_size(const char *name, int expect_sliver_flip)
{
    static const double fractions[2] = {0.01, 0.03};
    fbf_mesh m;
    fbf_body *b;
    double lo[3], hi[3], diag = 0.0, unit, *x0, *x;
    char what[96];
    int i, d, k, slivers = 0;
    load_mesh(name, &m);
    b = create_culled_linear(&m);
    for (d = 0; d < 3; d++) lo[d] = hi[d] = m.positions[d];
    for (i = 0; i < 3 * m.vertex_count; i++) {
        lo[i % 3] = fmin(lo[i % 3], m.positions[i]);
        hi[i % 3] = fmax(hi[i % 3], m.positions[i]);
    }
    for (d = 0; d < 3; d++) diag += (hi[d] - lo[d]) * (hi[d] - lo[d]);
    diag = sqrt(diag);
    fix_top(b, &m);
    set_gravity(b, -1e-4);
    step_ok(b, 1);
    unit = max_displacement(b, &m) / 1e-4; /* displacement per unit of gravity */
    x0 = new_xyz(m.vertex_count);
    ck_assert_int_eq(fbf_body_get_rest_positions(b, x0), FBF_OK);
    for (k = 0; k < 2; k++) {
        ck_assert_int_eq(fbf_body_reset(b), FBF_OK);
        set_gravity(b, -fractions[k] * diag / unit);
        snprintf(what, sizeof what, "%s at %g %%", name, 100 * fractions[k]);
        step_ok(b, 1);
        ck_assert_msg(fabs(max_displacement(b, &m) / diag - fractions[k]) < 0.1 * fractions[k],
                      "%s: |u| max %g of the diagonal", what, max_displacement(b, &m) / diag);
        assert_volume(b, &m, fbf_body_rest_volume(b), what);
        x = positions_of(b);
        assert_no_fold_from_rest(x0, x, &m, &slivers, what);
        free(x);
    }
    if (expect_sliver_flip) ck_assert_int_ge(slivers, 1);
    free(x0);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}

START_TEST(real_meshes_take_one_and_three_percent)
{
    takes_fractions_of_its_size("liver-smooth.obj", 1);
    takes_fractions_of_its_size("cow.obj", 0);
}
END_TEST

Suite *steps_suite(void)
{
    Suite *s = suite_create("steps");
    TCase *volume = tcase_create("volume"), *orders_tc = tcase_create("orders");
    TCase *diverged = tcase_create("diverged"), *api = tcase_create("api");
    tcase_add_test(volume, exact_volume_sphere);
    tcase_add_test(volume, exact_volume_culled_torus);
    tcase_add_test(volume, exact_volume_liver2);
    tcase_add_test(volume, exact_volume_far_from_origin);
    tcase_add_test(volume, paper_volume_drifts);
    tcase_add_test(orders_tc, orders_linear);
    tcase_add_test(orders_tc, orders_nonlinear);
    tcase_add_test(orders_tc, adaptive_beats_one_increment);
    tcase_add_test(diverged, sphere_force_diverges_or_stays_valid);
    tcase_add_test(diverged, ball_diverges_or_stays_valid);
    tcase_add_test(diverged, liver_drag_diverges_or_stays_valid);
    tcase_add_test(diverged, held_loads_succeed_with_a_tolerance);
    tcase_add_test(diverged, real_meshes_take_one_and_three_percent);
    tcase_add_test(api, set_volume_reaches_target_and_back);
    tcase_add_test(api, set_volume_reset_and_null);
    tcase_add_test(api, set_volume_far_below);
    tcase_add_test(api, displacements_do_not_depend_on_units);
    tcase_add_test(api, absolute_penalty_depends_on_units);
    tcase_add_test(api, stats_linear_euler);
    tcase_add_test(api, stats_nonlinear_midpoint);
    tcase_add_test(api, stats_count_rejected_increments);
    tcase_add_test(api, stats_sized_and_null);
    tcase_add_test(api, max_increment_displacement_refuses);
    tcase_add_test(api, new_def_fields_defaults_and_checks);
    tcase_set_timeout(volume, 600); /* liver2 takes 140 s under ASan */
    tcase_set_timeout(orders_tc, 300);
    tcase_set_timeout(diverged, 600);
    tcase_set_timeout(api, 300);
    suite_add_tcase(s, volume);
    suite_add_tcase(s, orders_tc);
    suite_add_tcase(s, diverged);
    suite_add_tcase(s, api);
    return s;
}
