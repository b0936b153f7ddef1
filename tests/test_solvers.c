/* All solvers agree (issue: fast solvers): every row of the solver table (src/solve.h) that this
 * build has gives the displacements and pressure of DENSE_LU to 1e-9 of the largest
 * displacement; ELIMINATE fixes exactly; solve_many is solve, bit for bit. */
#include "cases.h"
#include "helpers.h"
#include "suites.h"

#include "fiberfluid/paper.h"
#include "solve.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_SOLVERS = 16 };
/* The solvers of the table this build has, DENSE_LU (the reference) first; their number. */
static int SOLVERS;
static fbf_solver solvers[MAX_SOLVERS];

static void table_solvers(void)
{
    int i;
    SOLVERS = 0;
    solvers[SOLVERS++] = FBF_SOLVER_DENSE_LU;
    for (i = 0; i < fbf__solver_count(); i++) {
        const fbf_solver id = fbf__solver_row_at(i)->id;
        if (id != FBF_SOLVER_DENSE_LU && fbf_solver_available(id) && SOLVERS < MAX_SOLVERS)
            solvers[SOLVERS++] = id;
    }
}

static int defined_suitesparse(void)
{
#if defined(FBF_HAVE_SUITESPARSE) && FBF_HAVE_SUITESPARSE
    return 1;
#else
    return 0;
#endif
}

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
    test_skip_missing_solvers();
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
    test_skip_missing_solvers();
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
    test_skip_missing_solvers();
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
    test_skip_missing_solvers();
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
    test_skip_missing_solvers();
    for (s = 0; s < SOLVERS; s++) {
        def = test_def_for_mesh(&m);
        def.young[0] = def.young[1] = def.young[2] = 3.0;
        def.surface_tension = 3.0; /* the paper's sphere: without it g = 10 turns it inside out */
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
    const double g[3] = {0, 0, -2}; /* at -10 the ball (gamma 1) turns inside out */
    static double ref[3 * 242], u[3 * 242];
    char path[1024];
    fbf_mesh m;
    int s, i;
    double Pref = 0.0, zmax = -1e300;
    ck_assert_int_eq(fbf_mesh_load_obj(test_mesh_path("ball.obj", path, sizeof path), NULL, &m,
                                       NULL, 0), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 242);
    for (i = 0; i < m.vertex_count; i++) zmax = fmax(zmax, m.positions[3 * i + 2]);
    test_skip_missing_solvers();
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
    int s;
    ck_assert_int_eq(sphere(&c, (fbf_solver)42, u, &P), FBF_E_INVALID_ARGUMENT);
    bad.bc = (fbf_bc)7;
    ck_assert_int_eq(sphere(&bad, FBF_SOLVER_BLOCK, u, &P), FBF_E_INVALID_ARGUMENT);
    bad = c;
    bad.cutoff = -1.0;
    ck_assert_int_eq(sphere(&bad, FBF_SOLVER_BLOCK, u, &P), FBF_E_INVALID_ARGUMENT);
    bad.cutoff = 1e-3; /* shorter than every fiber */
    ck_assert_int_eq(sphere(&bad, FBF_SOLVER_BLOCK, u, &P), FBF_E_BAD_MESH);
    for (s = 0; s < fbf__solver_count(); s++) /* what this build lacks is refused */
        if (!fbf_solver_available(fbf__solver_row_at(s)->id))
            ck_assert_int_eq(sphere(&c, fbf__solver_row_at(s)->id, u, &P), FBF_E_UNSUPPORTED);
}
END_TEST

/* The table: one row per fbf_solver after AUTO, in order, each with its own name; the public
 * names and availability read it. */
START_TEST(table_has_every_solver_once)
{
    int i, j;
    ck_assert_int_eq(fbf__solver_count(), FBF_SOLVER_SPARSE_LU);
    for (i = 0; i < fbf__solver_count(); i++) {
        const fbf__solver_row *r = fbf__solver_row_at(i);
        ck_assert_int_eq(r->id, (fbf_solver)(i + 1));
        ck_assert_ptr_eq(fbf__solver_find(r->id), r);
        ck_assert_str_eq(fbf_solver_name(r->id), r->name);
        ck_assert(r->factor && r->solve && r->solve_many && r->free);
        for (j = 0; j < i; j++) ck_assert_str_ne(fbf__solver_row_at(j)->name, r->name);
        ck_assert_int_eq(fbf_solver_available(r->id),
                         !r->needs_sparse || defined_suitesparse());
    }
    ck_assert_ptr_null(fbf__solver_row_at(-1));
    ck_assert_ptr_null(fbf__solver_row_at(fbf__solver_count()));
    ck_assert_ptr_null(fbf__solver_find(FBF_SOLVER_AUTO));
    ck_assert_ptr_null(fbf__solver_find((fbf_solver)42));
    ck_assert_str_eq(fbf_solver_name(FBF_SOLVER_AUTO), "auto");
    ck_assert_ptr_null(fbf_solver_name((fbf_solver)42));
    ck_assert_int_eq(fbf_solver_available(FBF_SOLVER_AUTO), 1);
    ck_assert_int_eq(fbf_solver_available((fbf_solver)-1), 0);
}
END_TEST

/* m right-hand sides at once (fbf__system_solve_many, through each row's solve_many) give what m
 * single solves give, bit for bit: the rectangle (Dim 2) and the 162-vertex sphere (Dim 3, its
 * cap fixed, anisotropic so that BLOCK holds three factors, and isotropic: one shared). */
static void solve_many_is_solve(fbf_paper *p, fbf_solver solver, fbf_bc bc, int m)
{
    enum { M_MAX = 20 };
    fbf__system sys;
    fbf_timings t;
    double *one[M_MAX], *many[M_MAX];
    unsigned long long seed = 7;
    int k, r;
    ck_assert_int_le(m, M_MAX);
    memset(&sys, 0, sizeof sys);
    memset(&t, 0, sizeof t);
    ck_assert_int_eq(fbf__system_choose(&sys, p, NULL, solver, bc, NULL, 0), FBF_OK);
    ck_assert_int_eq(fbf__system_factor(&sys, &t), FBF_OK);
    for (k = 0; k < m; k++) {
        one[k] = test_new_vector(p->n);
        many[k] = test_new_vector(p->n);
        for (r = 1; r <= p->n; r++) one[k][r] = many[k][r] = test_uniform(&seed);
        ck_assert_int_eq(fbf__system_solve(&sys, one[k], NULL), FBF_OK);
    }
    ck_assert_int_eq(fbf__system_solve_many(&sys, many, m), FBF_OK);
    for (k = 0; k < m; k++) {
        ck_assert_msg(memcmp(one[k] + 1, many[k] + 1, (size_t)p->n * sizeof(double)) == 0,
                      "%s: right-hand side %d of %d differs", fbf_solver_name(solver), k, m);
        free(one[k]);
        free(many[k]);
    }
    ck_assert_int_eq(fbf__system_solve_many(&sys, many, 0), FBF_E_INVALID_ARGUMENT);
    fbf__system_free(&sys);
}

static void sphere_paper(fbf_paper *p, double yz)
{
    fbf_mesh m;
    int i, d;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_eq(fbf_paper_init_mesh(p, m.vertex_count, m.positions, m.triangle_count,
                                         m.triangles, NULL), FBF_OK);
    p->Yx = p->Yy = 3.0;
    p->Yz = yz;
    p->gamma = 3.0;
    for (i = 1; i <= p->NVertex; i++)
        for (d = 0; d < 3 && p->Z[i] >= 0.8 - 1e-9; d++) p->Fixed[i + d * p->NVertex] = 1;
    ck_assert_int_eq(fbf_vector_A(p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(p), FBF_OK);
    fbf_mesh_free(&m);
}

START_TEST(solve_many_equals_solve)
{
    static const int counts[3] = {1, 3, 11}; /* 11: more than one batch of 8 */
    int s, c, bc;
    test_skip_missing_solvers();
    for (s = 0; s < SOLVERS; s++)
        for (bc = 0; bc < 2; bc++)
            for (c = 0; c < 3; c++) {
                fbf_paper p;
                rectangle_ready(&p);
                solve_many_is_solve(&p, solvers[s], (fbf_bc)bc, counts[c]);
                fbf_paper_free(&p);
                sphere_paper(&p, 3.0);
                solve_many_is_solve(&p, solvers[s], (fbf_bc)bc, counts[c]);
                fbf_paper_free(&p);
                sphere_paper(&p, 5.0);
                solve_many_is_solve(&p, solvers[s], (fbf_bc)bc, counts[c]);
                fbf_paper_free(&p);
            }
}
END_TEST

Suite *solvers_suite(void)
{
    Suite *s = suite_create("solvers");
    table_solvers();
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
    tcase_add_test(t, table_has_every_solver_once);
    tcase_add_test(t, solve_many_equals_solve);
    tcase_set_timeout(t, 300);
    suite_add_tcase(s, t);
    return s;
}
