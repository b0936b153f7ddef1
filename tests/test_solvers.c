/* All solvers agree (issue: fast solvers): DENSE_LU, BLOCK, SPARSE and SPARSE_LU give the same
 * displacements and pressure to 1e-9 of the largest displacement; ELIMINATE fixes exactly. */
#include "cases.h"
#include "helpers.h"
#include "suites.h"

#include "fiberfluid/paper.h"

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

static double max_abs(const double *x, int n)
{
    double m = 0.0;
    int i;
    for (i = 0; i < n; i++) m = fabs(x[i]) > m ? fabs(x[i]) : m;
    return m;
}

static double max_diff(const double *x, const double *y, int n)
{
    double m = 0.0;
    int i;
    for (i = 0; i < n; i++) m = fabs(x[i] - y[i]) > m ? fabs(x[i] - y[i]) : m;
    return m;
}

/* The rectangle with its geometry and B, ready for fbf_paper_solve. */
static void rectangle_ready(fbf_paper *p)
{
    paper_rectangle(p);
    ck_assert_int_eq(fbf_vector_A(p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(p), FBF_OK);
    ck_assert_int_eq(fbf_vector_B(p), FBF_OK);
}

/* The rectangle through fbf_paper_solve; u[0..8] receives B[1..9]. */
static void rectangle(fbf_solver solver, fbf_bc bc, double u[9])
{
    fbf_paper p;
    rectangle_ready(&p);
    ck_assert_int_eq(fbf_paper_solve(&p, solver, bc), FBF_OK);
    memcpy(u, p.B + 1, 9 * sizeof *u);
    fbf_paper_free(&p);
}

START_TEST(rectangle_all_solvers)
{
    double ref[9], u[9];
    int s;
    rectangle(FBF_SOLVER_DENSE_LU, FBF_BC_PENALTY, ref);
    ck_assert_double_eq_tol(ref[1], -4.0, 1e-5); /* right corners to x = 11 */
    ck_assert_double_eq_tol(ref[8], -32.0, 1e-5);
    for (s = 1; s < SOLVERS; s++) {
        rectangle(solvers[s], FBF_BC_PENALTY, u);
        ck_assert_double_le(max_diff(u, ref, 8), 1e-9 * max_abs(ref, 8));
        ck_assert_double_eq_tol(u[8], ref[8], 1e-9 * fabs(ref[8]));
    }
}
END_TEST

/* A NaN or an infinity in B: every solver refuses it (FBF_E_NOT_FINITE) before solving. */
START_TEST(rectangle_rejects_non_finite_B)
{
    static const double bad[2] = {NAN, INFINITY};
    int s, k;
    for (s = 0; s < SOLVERS; s++)
        for (k = 0; k < 2; k++) {
            fbf_paper p;
            rectangle_ready(&p);
            p.B[3] = bad[k];
            ck_assert_int_eq(fbf_paper_solve(&p, solvers[s], FBF_BC_PENALTY), FBF_E_NOT_FINITE);
            fbf_paper_free(&p);
        }
}
END_TEST

START_TEST(rectangle_eliminate_is_exact)
{
    double pen[9], u[9];
    int s;
    rectangle(FBF_SOLVER_DENSE_LU, FBF_BC_PENALTY, pen);
    ck_assert_double_gt(fabs(pen[4]) + fabs(pen[5]), 1e-9); /* the penalty leaves B / 10^9 */
    for (s = 0; s < SOLVERS; s++) {
        rectangle(solvers[s], FBF_BC_ELIMINATE, u);
        ck_assert(u[0] == 0.0 && u[4] == 0.0 && u[5] == 0.0); /* exactly zero */
        ck_assert_double_eq_tol(u[1], -4.0, 1e-9);             /* the paper's x = 11, exactly */
        ck_assert_double_eq_tol(u[6], 16.0 / 3.0, 1e-9);
        ck_assert_double_eq_tol(u[8], -32.0, 1e-9);
    }
}
END_TEST

/* A sphere body with the cap fixed in all axes, extra per-axis fixes when anisotropic. */
typedef struct sphere_case {
    fbf_mode mode;
    double young[3];
    int per_axis;          /* fix a few free vertices in one axis only */
    double cutoff;
    fbf_bc bc;
} sphere_case;

static fbf_status sphere(const sphere_case *c, fbf_solver solver, double *pos, double *P)
{
    const double g[3] = {0.5, 0.0, -10.0}, f[3] = {0.3, -0.2, 0.1};
    fbf_body_def def;
    fbf_body *b = NULL;
    fbf_mesh m;
    fbf_status st;
    int i;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    def = test_def_for_mesh(&m);
    memcpy(def.young, c->young, sizeof def.young);
    def.surface_tension = 3.0;
    def.mode = c->mode;
    def.solver = solver;
    def.bc = c->bc;
    def.fiber_cutoff = c->cutoff;
    st = fbf_body_create(&def, &b);
    if (st != FBF_OK) {
        fbf_mesh_free(&m);
        return st;
    }
    for (i = 0; i < m.vertex_count; i++) {
        const double z = m.positions[3 * i + 2];
        if (z >= 0.8 - 1e-9) fbf_body_fix(b, i, FBF_AXIS_ALL);
        else if (c->per_axis && z < -0.9) fbf_body_fix(b, i, FBF_AXIS_X);
        else if (c->per_axis && z > 0.5) fbf_body_fix(b, i, FBF_AXIS_Y | FBF_AXIS_Z);
    }
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    ck_assert_int_eq(fbf_body_set_force(b, 40, f), FBF_OK);
    st = fbf_body_step(b, 3);
    ck_assert_int_eq(st, FBF_OK);
    fbf_body_get_displacements(b, pos);
    *P = fbf_body_pressure(b);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return FBF_OK;
}

static void all_solvers_agree(const sphere_case *c)
{
    static double ref[3 * 162], u[3 * 162];
    double Pref, P;
    int s;
    ck_assert_int_eq(sphere(c, FBF_SOLVER_DENSE_LU, ref, &Pref), FBF_OK);
    ck_assert_double_gt(max_abs(ref, 3 * 162), 1e-3);
    for (s = 1; s < SOLVERS; s++) {
        ck_assert_int_eq(sphere(c, solvers[s], u, &P), FBF_OK);
        ck_assert_double_le(max_diff(u, ref, 3 * 162), 1e-9 * max_abs(ref, 3 * 162));
        ck_assert_double_eq_tol(P, Pref, 1e-9 * fabs(Pref));
    }
}

START_TEST(sphere_all_solvers)
{
    const sphere_case c = {FBF_MODE_LINEAR, {3, 3, 3}, 0, 0.0, FBF_BC_PENALTY};
    all_solvers_agree(&c);
}
END_TEST

START_TEST(anisotropic_per_axis_all_solvers)
{
    const sphere_case c = {FBF_MODE_LINEAR, {3, 5, 8}, 1, 0.0, FBF_BC_PENALTY};
    all_solvers_agree(&c);
}
END_TEST

START_TEST(nonlinear_all_solvers)
{
    const sphere_case c = {FBF_MODE_NONLINEAR, {3, 4, 3}, 1, 0.0, FBF_BC_ELIMINATE};
    all_solvers_agree(&c);
}
END_TEST

START_TEST(cutoff_all_solvers)
{
    const sphere_case c = {FBF_MODE_LINEAR, {3, 3, 3}, 0, 0.8, FBF_BC_PENALTY};
    static double with[3 * 162], without[3 * 162];
    double P;
    const sphere_case full = {FBF_MODE_LINEAR, {3, 3, 3}, 0, 0.0, FBF_BC_PENALTY};
    all_solvers_agree(&c);
    ck_assert_int_eq(sphere(&c, FBF_SOLVER_AUTO, with, &P), FBF_OK);
    ck_assert_int_eq(sphere(&full, FBF_SOLVER_AUTO, without, &P), FBF_OK);
    ck_assert_double_gt(max_diff(with, without, 3 * 162), 1e-6); /* fewer fibers: another body */
}
END_TEST

START_TEST(eliminate_fixes_exactly_and_moves_supports_exactly)
{
    const double shift[3] = {0.0, 0.0, 0.05}, g[3] = {0, 0, -10};
    fbf_body_def def;
    fbf_body *b = NULL;
    fbf_mesh m;
    double *u;
    int i, s, top = 0;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    u = malloc(3 * sizeof *u * (size_t)m.vertex_count);
    for (i = 1; i < m.vertex_count; i++)
        if (m.positions[3 * i + 2] > m.positions[3 * top + 2]) top = i;
    for (s = 0; s < SOLVERS; s++) {
        def = test_def_for_mesh(&m);
        def.young[0] = def.young[1] = def.young[2] = 3.0;
        def.solver = solvers[s];
        def.bc = FBF_BC_ELIMINATE;
        ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
        test_fix_z_at_least(b, &m, 0.8 - 1e-9);
        ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
        ck_assert_int_eq(fbf_body_set_displacement(b, top, shift), FBF_OK);
        ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
        fbf_body_get_displacements(b, u);
        for (i = 0; i < m.vertex_count; i++)
            if (m.positions[3 * i + 2] >= 0.8 - 1e-9 && i != top)
                ck_assert(u[3 * i] == 0.0 && u[3 * i + 1] == 0.0 && u[3 * i + 2] == 0.0);
        ck_assert_double_eq_tol(u[3 * top + 2], 0.05, 1e-15);
        ck_assert(u[3 * top] == 0.0);
        fbf_body_destroy(b);
    }
    free(u);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(real_mesh_all_solvers)
{
    const double g[3] = {0, 0, -10};
    static double ref[3 * 242], u[3 * 242];
    char path[1024];
    fbf_mesh m;
    int s, i;
    double Pref = 0.0, zmax = -1e300;
    ck_assert_int_eq(fbf_mesh_load_obj(test_mesh_path("ball.obj", path, sizeof path), NULL, &m,
                                       NULL, 0), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 242);
    for (i = 0; i < m.vertex_count; i++) zmax = fmax(zmax, m.positions[3 * i + 2]);
    for (s = 0; s < SOLVERS; s++) {
        fbf_body_def def = test_def_for_mesh(&m);
        fbf_body *b = NULL;
        def.young[0] = def.young[1] = def.young[2] = 3.0;
        def.surface_tension = 1.0;
        def.solver = solvers[s];
        ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
        for (i = 0; i < m.vertex_count; i++)
            if (m.positions[3 * i + 2] > zmax - 0.3) fbf_body_fix(b, i, FBF_AXIS_ALL);
        fbf_body_set_acceleration(b, g);
        ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
        fbf_body_get_displacements(b, s == 0 ? ref : u);
        if (s == 0) Pref = fbf_body_pressure(b);
        else {
            ck_assert_double_le(max_diff(u, ref, 3 * 242), 1e-9 * max_abs(ref, 3 * 242));
            ck_assert_double_eq_tol(fbf_body_pressure(b), Pref, 1e-9 * fabs(Pref));
        }
        fbf_body_destroy(b);
    }
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(solver_choice_is_checked)
{
    const sphere_case c = {FBF_MODE_LINEAR, {3, 3, 3}, 0, 0.0, FBF_BC_PENALTY};
    double u[3 * 162], P;
    sphere_case bad = c;
    ck_assert_int_eq(sphere(&c, (fbf_solver)42, u, &P), FBF_E_INVALID_ARGUMENT);
    bad.bc = (fbf_bc)7;
    ck_assert_int_eq(sphere(&bad, FBF_SOLVER_BLOCK, u, &P), FBF_E_INVALID_ARGUMENT);
    bad = c;
    bad.cutoff = -1.0;
    ck_assert_int_eq(sphere(&bad, FBF_SOLVER_BLOCK, u, &P), FBF_E_INVALID_ARGUMENT);
    bad.cutoff = 1e-3; /* shorter than every fiber */
    ck_assert_int_eq(sphere(&bad, FBF_SOLVER_BLOCK, u, &P), FBF_E_BAD_MESH);
#if !(defined(FBF_HAVE_SUITESPARSE) && FBF_HAVE_SUITESPARSE)
    ck_assert_int_eq(sphere(&c, FBF_SOLVER_SPARSE, u, &P), FBF_E_UNSUPPORTED);
    ck_assert_int_eq(sphere(&c, FBF_SOLVER_SPARSE_LU, u, &P), FBF_E_UNSUPPORTED);
#endif
}
END_TEST

Suite *solvers_suite(void)
{
    Suite *s = suite_create("solvers");
    TCase *t = tcase_create("solvers");
    tcase_add_test(t, rectangle_all_solvers);
    tcase_add_test(t, rectangle_eliminate_is_exact);
    tcase_add_test(t, rectangle_rejects_non_finite_B);
    tcase_add_test(t, sphere_all_solvers);
    tcase_add_test(t, anisotropic_per_axis_all_solvers);
    tcase_add_test(t, nonlinear_all_solvers);
    tcase_add_test(t, cutoff_all_solvers);
    tcase_add_test(t, eliminate_fixes_exactly_and_moves_supports_exactly);
    tcase_add_test(t, real_mesh_all_solvers);
    tcase_add_test(t, solver_choice_is_checked);
    tcase_set_timeout(t, 300);
    suite_add_tcase(s, t);
    return s;
}
