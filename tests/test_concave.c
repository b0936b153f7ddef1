/* Concave objects through the host API: culling keeps every fiber of a convex body, the culled
 * system gives the same answer by every solver, the volume row holds, and re-culling follows
 * the shape. */
#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#if defined(FBF_HAVE_SUITESPARSE) && FBF_HAVE_SUITESPARSE
#define SOLVERS 4
#else
#define SOLVERS 2
#endif
static const fbf_solver solvers[4] = {FBF_SOLVER_DENSE_LU, FBF_SOLVER_BLOCK, FBF_SOLVER_SPARSE,
                                      FBF_SOLVER_SPARSE_LU};

static fbf_body_def concave_def(const fbf_mesh *m, fbf_solver solver, fbf_mode mode, int recull)
{
    fbf_body_def def = test_def_for_mesh(m);
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 1.0;
    def.cull_concave = 1;
    def.solver = solver;
    def.mode = mode;
    def.recull_each_step = recull;
    return def;
}

static fbf_body *create(const fbf_body_def *def)
{
    fbf_body *b = NULL;
    ck_assert_int_eq(fbf_body_create(def, &b), FBF_OK);
    return b;
}

static fbf_body *make(const fbf_mesh *m, fbf_solver solver, fbf_mode mode, int recull)
{
    const fbf_body_def def = concave_def(m, solver, mode, recull);
    return create(&def);
}

/* Hangs the body by its vertices with z above top - 0.1. */
static void hang(fbf_body *b, const fbf_mesh *m)
{
    double top = -HUGE_VAL;
    int i;
    for (i = 0; i < m->vertex_count; i++) top = fmax(top, m->positions[3 * i + 2]);
    for (i = 0; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] > top - 0.1) fbf_body_fix(b, i, FBF_AXIS_ALL);
}

START_TEST(convex_body_keeps_every_fiber)
{
    fbf_mesh m;
    fbf_body *b;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    b = make(&m, FBF_SOLVER_AUTO, FBF_MODE_LINEAR, 0);
    ck_assert_int_eq(fbf_body_fiber_count(b), 162 * 161 / 2);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(torus_culled_all_solvers_agree)
{
    const double g[3] = {0.0, 0.0, -10.0};
    fbf_mesh m;
    double *ref, *u, Pref = 0.0, scale = 0.0;
    int s, k, count = 0;
    ck_assert_int_eq(fbf_mesh_torus(1.0, 0.3, 24, 8, NULL, &m), FBF_OK);
    ref = calloc(3 * (size_t)m.vertex_count, sizeof *ref);
    u = calloc(3 * (size_t)m.vertex_count, sizeof *u);
    test_skip_missing_solvers();
    for (s = 0; s < SOLVERS; s++) {
        fbf_body *b = make(&m, solvers[s], FBF_MODE_LINEAR, 0);
        if (s == 0) count = fbf_body_fiber_count(b);
        ck_assert_int_eq(fbf_body_fiber_count(b), count);
        hang(b, &m);
        fbf_body_set_acceleration(b, g);
        ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
        fbf_body_get_displacements(b, s == 0 ? ref : u);
        if (s == 0) {
            Pref = fbf_body_pressure(b);
            for (k = 0; k < 3 * m.vertex_count; k++) scale = fmax(scale, fabs(ref[k]));
        } else {
            double worst = 0.0;
            for (k = 0; k < 3 * m.vertex_count; k++) worst = fmax(worst, fabs(u[k] - ref[k]));
            ck_assert_double_le(worst, 1e-9 * scale);
            ck_assert_double_eq_tol(fbf_body_pressure(b), Pref, 1e-9 * fabs(Pref));
        }
        fbf_body_destroy(b);
    }
    /* The hole: fibers across it are gone, so fewer than all pairs remain. */
    ck_assert_int_lt(count, m.vertex_count * (m.vertex_count - 1) / 2);
    ck_assert_double_gt(scale, 1e-3);
    free(ref);
    free(u);
    fbf_mesh_free(&m);
}
END_TEST

/* The paper's linearised volume row (Eq. 5) holds for the increment with culled fibers. */
START_TEST(culled_volume_row_holds)
{
    const double g[3] = {0.0, -1.0, 0.0}; /* at -10 in one linear increment a face inverts */
    fbf_body_def def;
    char path[1024];
    fbf_mesh m;
    fbf_body *b;
    double *S, *u, dot = 0.0, scale = 0.0, ylo = HUGE_VAL;
    int i, k;
    ck_assert_int_eq(fbf_mesh_load_obj(test_mesh_path("liver2.obj", path, sizeof path), NULL, &m,
                                       NULL, 0), FBF_OK);
    S = calloc(3 * (size_t)m.vertex_count, sizeof *S);
    u = calloc(3 * (size_t)m.vertex_count, sizeof *u);
    def = concave_def(&m, FBF_SOLVER_AUTO, FBF_MODE_LINEAR, 0);
    test_paper_scheme(&def);
    b = create(&def);
    ck_assert_int_lt(fbf_body_fiber_count(b), m.vertex_count * (m.vertex_count - 1) / 2);
    for (i = 0; i < m.vertex_count; i++) ylo = fmin(ylo, m.positions[3 * i + 1]);
    for (i = 0; i < m.vertex_count; i++)
        if (m.positions[3 * i + 1] < ylo + 0.1) fbf_body_fix(b, i, FBF_AXIS_ALL);
    fbf_body_get_vertex_areas(b, S); /* the rest shape's: the linear matrix's S */
    fbf_body_set_acceleration(b, g);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_get_displacements(b, u);
    for (k = 0; k < 3 * m.vertex_count; k++) {
        dot += S[k] * u[k];
        scale += fabs(S[k] * u[k]);
    }
    ck_assert_double_gt(scale, 0.0);
    ck_assert_double_le(fabs(dot), 1e-12 * scale); /* Eq. 5 on the increment */
    fbf_body_destroy(b);
    free(S);
    free(u);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(recull_follows_the_shape)
{
    const double g1[3] = {0.0, 0.0, -10.0}, g2[3] = {0.0, 0.0, -20.0};
    fbf_mesh m, moved;
    fbf_body *b, *fresh;
    double *xyz;
    ck_assert_int_eq(fbf_mesh_torus(1.0, 0.3, 24, 8, NULL, &m), FBF_OK);
    xyz = calloc(3 * (size_t)m.vertex_count, sizeof *xyz);
    b = make(&m, FBF_SOLVER_AUTO, FBF_MODE_NONLINEAR, 1);
    hang(b, &m);
    fbf_body_set_acceleration(b, g1);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_get_positions(b, xyz);
    fbf_body_set_acceleration(b, g2);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK); /* culls from the shape after step 1 */
    moved = m;
    moved.positions = xyz;
    fresh = make(&moved, FBF_SOLVER_AUTO, FBF_MODE_LINEAR, 0);
    ck_assert_int_eq(fbf_body_fiber_count(b), fbf_body_fiber_count(fresh));
    fbf_body_destroy(fresh);
    fbf_body_destroy(b);
    free(xyz);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(fiber_count_with_cutoff)
{
    fbf_body_def def;
    fbf_body *b = NULL;
    fbf_mesh m;
    ck_assert_int_eq(fbf_mesh_octahedron(1.0, NULL, &m), FBF_OK);
    def = test_def_for_mesh(&m);
    def.fiber_cutoff = 1.5; /* keeps the 12 edges (sqrt 2), drops the 3 diameters (2) */
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(fbf_body_fiber_count(b), 12);
    fbf_body_destroy(b);
    ck_assert_int_eq(fbf_body_fiber_count(NULL), 0);
    fbf_mesh_free(&m);
}
END_TEST

Suite *concave_suite(void)
{
    Suite *s = suite_create("concave");
    TCase *t = tcase_create("concave");
    tcase_add_test(t, convex_body_keeps_every_fiber);
    tcase_add_test(t, torus_culled_all_solvers_agree);
    tcase_add_test(t, culled_volume_row_holds);
    tcase_add_test(t, recull_follows_the_shape);
    tcase_add_test(t, fiber_count_with_cutoff);
    tcase_set_timeout(t, 300);
    suite_add_tcase(s, t);
    return s;
}
