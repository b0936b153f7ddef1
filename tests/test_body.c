/* The host API: stepping semantics, linear and nonlinear modes, and the tie to the paper layer. */
#include "cases.h"
#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The paper's sphere as a body (cap z >= 0.8 fixed), stepped by the paper's scheme. */
static fbf_body *sphere_body(fbf_mode mode, fbf_mesh *m)
{
    fbf_body_def def;
    fbf_body *b = NULL;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, m), FBF_OK);
    def = test_sphere_def(m, mode);
    test_paper_scheme(&def); /* this suite pins the paper's scheme; tests/test_steps.c the rest */
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, m, 0.8 - 1e-9), FBF_OK);
    return b;
}

static double max_abs_diff(const double *a, const double *b, int n)
{
    double worst = 0.0;
    int i;
    for (i = 0; i < n; i++)
        if (fabs(a[i] - b[i]) > worst) worst = fabs(a[i] - b[i]);
    return worst;
}

static void gravity(fbf_body *b, double gz)
{
    const double a[3] = {0, 0, gz};
    ck_assert_int_eq(fbf_body_set_acceleration(b, a), FBF_OK);
}

START_TEST(sphere_api_matches_paper_layer)
{
    static sphere_run paper;
    double pos[3 * 162];
    fbf_mesh m;
    fbf_body *b = sphere_body(FBF_MODE_LINEAR, &m);
    run_paper_sphere(10, &paper);
    gravity(b, -10.0);
    ck_assert_int_eq(fbf_body_step(b, 10), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(b, pos), FBF_OK);
    /* Same positions to 1e-12 of the largest displacement, same pressure. */
    ck_assert_double_le(max_abs_diff(pos, paper.positions, 3 * 162),
                        1e-12 * max_abs_diff(paper.positions, paper.rest, 3 * 162));
    ck_assert_double_eq_tol(fbf_body_pressure(b), paper.pressure, 1e-12 * fabs(paper.pressure));
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* The paper's scheme in nonlinear mode (test_paper_scheme: refactor_iterations = 0, the
 * paper's factorization per increment, issue 21) reproduces the paper layer's nonlinear loop to
 * rounding: 1e-13 of the largest displacement (measured 1.2e-15). The default CG path
 * (refactor_iterations = FBF_DEFAULT_REFACTOR_ITERATIONS) solves to its tolerance instead
 * (measured 1.7e-11, the CG's 1e-10 residual): the paper's settings must say 0. Returns the
 * largest difference of the positions over the largest displacement. */
static double nonlinear_against_paper(int refactor_iterations, const sphere_run *paper)
{
    double pos[3 * 162];
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b = NULL;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    def = test_sphere_def(&m, FBF_MODE_NONLINEAR);
    test_paper_scheme(&def);
    ck_assert_int_eq(def.refactor_iterations, 0);
    def.refactor_iterations = refactor_iterations;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8 - 1e-9), FBF_OK);
    gravity(b, -10.0);
    ck_assert_int_eq(fbf_body_step(b, 10), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(b, pos), FBF_OK);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return max_abs_diff(pos, paper->positions, 3 * 162) /
           max_abs_diff(paper->positions, paper->rest, 3 * 162);
}

START_TEST(sphere_nonlinear_matches_paper_layer)
{
    static sphere_run paper;
    double exact, cg;
    run_paper_sphere_mode(10, 1, &paper);
    exact = nonlinear_against_paper(0, &paper);
    cg = nonlinear_against_paper(FBF_DEFAULT_REFACTOR_ITERATIONS, &paper);
    ck_assert_double_le(exact, 1e-13);
    ck_assert_double_gt(cg, 1e-13); /* why test_paper_scheme sets 0 */
}
END_TEST

START_TEST(one_step_of_ten_equals_ten_steps_of_one)
{
    double once[3 * 162], apart[3 * 162];
    fbf_mesh m1, m2;
    fbf_body *b1 = sphere_body(FBF_MODE_LINEAR, &m1), *b2 = sphere_body(FBF_MODE_LINEAR, &m2);
    int k;
    gravity(b1, -10.0);
    ck_assert_int_eq(fbf_body_step(b1, 10), FBF_OK);
    for (k = 1; k <= 10; k++) {
        gravity(b2, -k);
        ck_assert_int_eq(fbf_body_step(b2, 1), FBF_OK);
    }
    fbf_body_get_positions(b1, once);
    fbf_body_get_positions(b2, apart);
    ck_assert_double_le(max_abs_diff(once, apart, 3 * 162), 1e-12);
    ck_assert_double_eq_tol(fbf_body_pressure(b1), fbf_body_pressure(b2), 1e-10);
    fbf_body_destroy(b1);
    fbf_body_destroy(b2);
    fbf_mesh_free(&m1);
    fbf_mesh_free(&m2);
}
END_TEST

START_TEST(linear_mode_factors_once)
{
    fbf_mesh m;
    fbf_body *b = sphere_body(FBF_MODE_LINEAR, &m);
    fbf_timings t;
    int v;
    gravity(b, -1.0);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_timings(b, &t), FBF_OK);
    ck_assert_double_gt(t.factor, 0.0);
    gravity(b, -2.0);
    ck_assert_int_eq(fbf_body_step(b, 3), FBF_OK);
    fbf_body_get_timings(b, &t);
    ck_assert_double_eq(t.factor, 0.0); /* back-substitution only */
    ck_assert_double_gt(t.solve, 0.0);
    /* under the paper's penalty a new fix refactors once (since 0.5.0; a constraint on the
     * factor under ELIMINATE: suite interactive), then the steps back-substitute again */
    ck_assert_int_eq(fbf_body_fix(b, 0, FBF_AXIS_X), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_get_timings(b, &t);
    ck_assert_double_gt(t.factor, 0.0);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_get_timings(b, &t);
    ck_assert_double_eq(t.factor, 0.0);
    for (v = 0; fbf_body_is_fixed(b, v) != FBF_AXIS_ALL; v++) continue;
    ck_assert_int_eq(fbf_body_fix(b, v, 0), FBF_OK); /* a freed axis changes the matrix */
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_get_timings(b, &t);
    ck_assert_double_gt(t.factor, 0.0);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(decompression_returns_near_rest)
{
    double pos[3 * 162], rest[3 * 162], loaded;
    fbf_mesh m;
    fbf_body *b = sphere_body(FBF_MODE_LINEAR, &m);
    fbf_body_get_rest_positions(b, rest);
    ck_assert_double_le(max_abs_diff(rest, m.positions, 3 * 162), 0.0);
    gravity(b, -10.0);
    ck_assert_int_eq(fbf_body_step(b, 20), FBF_OK);
    fbf_body_get_positions(b, pos);
    loaded = max_abs_diff(pos, rest, 3 * 162);
    ck_assert_double_gt(loaded, 1e-2);
    gravity(b, 0.0);
    ck_assert_int_eq(fbf_body_step(b, 20), FBF_OK);
    fbf_body_get_positions(b, pos);
    ck_assert_double_lt(max_abs_diff(pos, rest, 3 * 162), 0.1 * loaded);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(volume_is_kept_to_first_order)
{
    fbf_mesh m;
    fbf_body *b = sphere_body(FBF_MODE_NONLINEAR, &m);
    double v0 = fbf_body_volume(b), pos[3 * 162];
    ck_assert_double_eq_tol(v0, 4.0 / 3.0 * 3.14159265358979 * 0.95, 0.1); /* icosphere(2) */
    gravity(b, -10.0);
    ck_assert_int_eq(fbf_body_step(b, 40), FBF_OK);
    fbf_body_get_positions(b, pos);
    ck_assert_double_gt(max_abs_diff(pos, m.positions, 3 * 162), 0.05);
    ck_assert_double_lt(fabs(fbf_body_volume(b) - v0), 0.01 * v0);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

static double sag_with_law(fbf_young_law law, double alpha)
{
    fbf_body_def def;
    fbf_body *b = NULL;
    fbf_mesh m;
    double pos[3 * 162], sag;
    int i, low = 0;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    def = test_sphere_def(&m, FBF_MODE_NONLINEAR);
    def.young_law = law;
    def.young_law_user = &alpha;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    test_fix_z_at_least(b, &m, 0.8 - 1e-9);
    for (i = 0; i < m.vertex_count; i++)
        if (m.positions[3 * i + 2] < m.positions[3 * low + 2]) low = i;
    gravity(b, -10.0);
    ck_assert_int_eq(fbf_body_step(b, 10), FBF_OK);
    fbf_body_get_positions(b, pos);
    sag = m.positions[3 * low + 2] - pos[3 * low + 2];
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return sag;
}

START_TEST(nonlinear_strain_law)
{
    double plain = sag_with_law(NULL, 0.0);
    double zero = sag_with_law(fbf_young_exponential, 0.0);
    double stiff = sag_with_law(fbf_young_exponential, 20.0);
    ck_assert_double_gt(plain, 0.01);
    ck_assert_double_eq_tol(zero, plain, 1e-12); /* exp(0 * strain) = 1 */
    ck_assert_double_lt(stiff, 0.9 * plain);     /* stretched fibers stiffen */
    ck_assert_double_eq_tol(fbf_young_exponential(2.0, 0.5, &(double){2.0}), 2.0 * exp(1.0), 1e-15);
}
END_TEST

START_TEST(prescribed_displacement_moves_support)
{
    const double d[3] = {0.0, 0.0, 0.05};
    double pos[3 * 162];
    fbf_mesh m;
    fbf_body *b = sphere_body(FBF_MODE_LINEAR, &m);
    int top = 0, i;
    for (i = 1; i < m.vertex_count; i++)
        if (m.positions[3 * i + 2] > m.positions[3 * top + 2]) top = i;
    ck_assert_int_eq(fbf_body_set_displacement(b, top, d), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
    fbf_body_get_positions(b, pos);
    ck_assert_double_eq_tol(pos[3 * top + 2], m.positions[3 * top + 2] + 0.05, 1e-6);
    ck_assert_double_eq_tol(pos[3 * top], m.positions[3 * top], 1e-6);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Fixing and freeing an axis: a freed axis drops its prescribed displacement (the body moves as
 * if it had never been prescribed), a newly fixed one holds the vertex where it is, and a later
 * target counts from the rest position again. Both boundary conditions. */
START_TEST(refixed_vertex_counts_from_rest)
{
    const double d1[3] = {0.1, 0.0, 0.0}, d2[3] = {0.2, 0.0, 0.0};
    double pos[3 * 162], twin_pos[3 * 162], held[3];
    fbf_mesh m;
    int bc, v = 0, i, k;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    for (i = 1; i < m.vertex_count; i++) /* a vertex near the equator, far from the cap */
        if (fabs(m.positions[3 * i + 2]) < fabs(m.positions[3 * v + 2])) v = i;
    for (bc = 0; bc < 2; bc++) {
        fbf_body_def def = test_sphere_def(&m, FBF_MODE_LINEAR);
        fbf_body *b = NULL, *twin = NULL;
        def.bc = bc ? FBF_BC_ELIMINATE : FBF_BC_PENALTY;
        ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
        ck_assert_int_eq(fbf_body_create(&def, &twin), FBF_OK);
        ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8 - 1e-9), FBF_OK);
        ck_assert_int_eq(test_fix_z_at_least(twin, &m, 0.8 - 1e-9), FBF_OK);
        ck_assert_int_eq(fbf_body_fix(b, v, FBF_AXIS_ALL), FBF_OK);
        ck_assert_int_eq(fbf_body_set_displacement(b, v, d1), FBF_OK);
        ck_assert_int_eq(fbf_body_fix(b, v, 0), FBF_OK); /* freed: d1 is dropped */
        gravity(b, -1.0);
        gravity(twin, -1.0);
        ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
        ck_assert_int_eq(fbf_body_step(twin, 1), FBF_OK);
        fbf_body_get_positions(b, pos);
        fbf_body_get_positions(twin, twin_pos);
        ck_assert_double_le(max_abs_diff(pos, twin_pos, 3 * m.vertex_count), 1e-12);
        ck_assert_double_gt(fabs(pos[3 * v + 2] - m.positions[3 * v + 2]), 1e-3); /* it sagged */
        memcpy(held, pos + 3 * v, sizeof held);
        ck_assert_int_eq(fbf_body_fix(b, v, FBF_AXIS_ALL), FBF_OK); /* held where it is */
        gravity(b, -2.0);
        ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
        fbf_body_get_positions(b, pos);
        for (k = 0; k < 3; k++) ck_assert_double_eq_tol(pos[3 * v + k], held[k], 1e-6);
        ck_assert_int_eq(fbf_body_set_displacement(b, v, d2), FBF_OK); /* from the rest position */
        ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
        fbf_body_get_positions(b, pos);
        for (k = 0; k < 3; k++)
            ck_assert_double_eq_tol(pos[3 * v + k], m.positions[3 * v + k] + d2[k], 1e-6);
        fbf_body_destroy(b);
        fbf_body_destroy(twin);
    }
    fbf_mesh_free(&m);
}
END_TEST

/* A force alone (no gravity) moves its vertex along it, and moves it twice as far at twice the
 * force (linear mode); a zero force afterwards brings it back. */
START_TEST(force_moves_its_vertex)
{
    const double f1[3] = {0.5, 0.0, 0.0}, f2[3] = {1.0, 0.0, 0.0}, none[3] = {0.0, 0.0, 0.0};
    double pos[3 * 162], u1, u2;
    fbf_mesh m;
    fbf_body *b = sphere_body(FBF_MODE_LINEAR, &m);
    int v = 0, i;
    for (i = 1; i < m.vertex_count; i++) /* the vertex furthest along +x */
        if (m.positions[3 * i] > m.positions[3 * v]) v = i;
    ck_assert_int_eq(fbf_body_set_force(b, v, f1), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_get_positions(b, pos);
    u1 = pos[3 * v] - m.positions[3 * v];
    ck_assert_double_gt(u1, 1e-4);
    ck_assert_int_eq(fbf_body_set_force(b, v, f2), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_get_positions(b, pos);
    u2 = pos[3 * v] - m.positions[3 * v];
    ck_assert_double_eq_tol(u2, 2.0 * u1, 0.05 * u1); /* linear to first order */
    ck_assert_int_eq(fbf_body_set_force(b, v, none), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_get_positions(b, pos);
    ck_assert_double_le(fabs(pos[3 * v] - m.positions[3 * v]), 0.05 * u1);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* The same sphere moved 1e6 and 1e8 away from the origin (world coordinates): it is accepted,
 * encloses the same volume, and sags the same under gravity. */
START_TEST(far_from_origin_same_as_at_origin)
{
    static const double offsets[2] = {1e6, 1e8};
    double u0[3 * 162], u[3 * 162], v0, scale = 0.0;
    fbf_mesh m;
    fbf_body *b = sphere_body(FBF_MODE_LINEAR, &m);
    int t, k;
    gravity(b, -1.0);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(b, u0), FBF_OK);
    v0 = fbf_body_volume(b);
    for (k = 0; k < 3 * m.vertex_count; k++) scale = fmax(scale, fabs(u0[k]));
    fbf_body_destroy(b);
    for (t = 0; t < 2; t++) {
        fbf_mesh far = m;
        fbf_body_def def;
        double *xyz = malloc(3 * (size_t)m.vertex_count * sizeof *xyz);
        ck_assert_ptr_nonnull(xyz);
        for (k = 0; k < 3 * m.vertex_count; k++) xyz[k] = m.positions[k] + offsets[t];
        far.positions = xyz;
        def = test_sphere_def(&far, FBF_MODE_LINEAR);
        test_paper_scheme(&def);
        ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
        ck_assert_int_eq(test_fix_z_at_least(b, &far, offsets[t] + 0.8 - 1e-9), FBF_OK);
        gravity(b, -1.0);
        ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
        ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
        ck_assert_double_le(max_abs_diff(u, u0, 3 * m.vertex_count),
                            1e-6 * scale * offsets[t] / 1e6);
        ck_assert_double_eq_tol(fbf_body_volume(b), v0, 1e-6 * v0 * offsets[t] / 1e6);
        fbf_body_destroy(b);
        free(xyz);
    }
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(reset_and_read_outs)
{
    double pos[3 * 162], disp[3 * 162], area[3 * 162], total = 0.0, surface = 0.0;
    float posf[3 * 162];
    fbf_mesh m;
    fbf_body *b = sphere_body(FBF_MODE_LINEAR, &m);
    int i, k;
    ck_assert_int_eq(fbf_body_vertex_count(b), 162);
    gravity(b, -5.0);
    ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
    fbf_body_get_positions(b, pos);
    fbf_body_get_positions_f(b, posf);
    fbf_body_get_displacements(b, disp);
    for (i = 0; i < 3 * 162; i++) {
        ck_assert(posf[i] == (float)pos[i]);
        ck_assert_double_eq(disp[i], pos[i] - m.positions[i]);
    }
    fbf_body_get_vertex_areas(b, area);
    for (i = 0; i < 162; i++)
        total += sqrt(area[3 * i] * area[3 * i] + area[3 * i + 1] * area[3 * i + 1] +
                      area[3 * i + 2] * area[3 * i + 2]);
    for (k = 0; k < m.triangle_count; k++) { /* surface area of the deformed shape */
        const double *p0 = pos + 3 * m.triangles[3 * k], *p1 = pos + 3 * m.triangles[3 * k + 1],
                     *p2 = pos + 3 * m.triangles[3 * k + 2];
        double u[3], v[3], n[3];
        for (i = 0; i < 3; i++) u[i] = p1[i] - p0[i], v[i] = p2[i] - p0[i];
        n[0] = u[1] * v[2] - u[2] * v[1];
        n[1] = u[2] * v[0] - u[0] * v[2];
        n[2] = u[0] * v[1] - u[1] * v[0];
        surface += 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    ck_assert_double_eq_tol(total, surface, 1e-12 * surface); /* Eq. 2 on the current shape */
    ck_assert_double_ne(fbf_body_pressure(b), 0.0);
    ck_assert_int_eq(fbf_body_reset(b), FBF_OK);
    fbf_body_get_positions(b, pos);
    ck_assert_double_eq(max_abs_diff(pos, m.positions, 3 * 162), 0.0);
    ck_assert_double_eq(fbf_body_pressure(b), 0.0);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK); /* no targets left: nothing moves */
    fbf_body_get_positions(b, pos);
    ck_assert_double_le(max_abs_diff(pos, m.positions, 3 * 162), 0.0);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(failed_step_keeps_linear_factors)
{
    const double huge[3] = {1e308, 1e308, 1e308}, none[3] = {0.0, 0.0, 0.0};
    fbf_mesh m;
    fbf_body *b = sphere_body(FBF_MODE_LINEAR, &m);
    fbf_timings t;
    gravity(b, -1.0);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_set_force(b, 100, huge), FBF_OK);
    ck_assert_int_ne(fbf_body_step(b, 1), FBF_OK); /* the shape degenerates: rolled back */
    ck_assert_int_eq(fbf_body_set_force(b, 100, none), FBF_OK);
    gravity(b, -2.0);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_get_timings(b, &t);
    ck_assert_double_eq(t.factor, 0.0); /* the rest-shape factors survived the failure */
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(version_query)
{
    ck_assert_int_eq(fbf_version(), FBF_VERSION_NUMBER);
    ck_assert_int_eq(FBF_VERSION_NUMBER, FBF_VERSION_MAJOR * 10000 + FBF_VERSION_MINOR * 100 +
                                             FBF_VERSION_PATCH);
    ck_assert_str_eq(fbf_status_string(FBF_E_SINGULAR),
                     "singular system (too few fixed degrees of freedom?)");
    ck_assert_str_eq(fbf_status_string((fbf_status)999), "unknown status");
}
END_TEST

static double negative_law(double young0, double strain, void *user)
{
    (void)young0, (void)strain, (void)user;
    return -1.0;
}

/* A strain law that returns a modulus <= 0 fails the step with a message naming the law, and the
 * body stays as it was. */
START_TEST(bad_young_law_is_named)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    const double g[3] = {0.0, 0.0, -1.0};
    uint64_t hash;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    def = test_sphere_def(&m, FBF_MODE_NONLINEAR);
    def.young_law = negative_law;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    hash = fbf_body_state_hash(b);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_E_INVALID_ARGUMENT);
    ck_assert_msg(strstr(fbf_body_last_error(b), "young_law") != NULL, "message: %s",
                  fbf_body_last_error(b));
    ck_assert(fbf_body_state_hash(b) == hash);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* fbf_version_string is the library's own major.minor.patch, the one fbf_version() counts. */
START_TEST(version_string_matches_number)
{
    char expect[32];
    const int v = fbf_version();
    snprintf(expect, sizeof expect, "%d.%d.%d", v / 10000, v / 100 % 100, v % 100);
    ck_assert_str_eq(fbf_version_string(), expect);
    ck_assert_str_eq(fbf_version_string(), FBF_VERSION_STRING);
}
END_TEST

/* A message cut to a small buffer is its first error_size - 1 bytes; FBF_ERROR_SIZE holds it. */
START_TEST(error_buffers_truncate_as_documented)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b = NULL;
    char full[FBF_ERROR_SIZE], cut[8], none[1] = {'x'};
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    def = test_def_for_mesh(&m);
    m.triangles[4] = m.triangles[3]; /* triangle 1 repeats a vertex */
    ck_assert_int_ne(fbf_body_create_ex(&def, &b, full, sizeof full), FBF_OK);
    ck_assert(b == NULL);
    ck_assert_uint_gt(strlen(full), sizeof cut);
    ck_assert_uint_lt(strlen(full), FBF_ERROR_SIZE);
    ck_assert_int_ne(fbf_body_create_ex(&def, &b, cut, sizeof cut), FBF_OK);
    ck_assert_uint_eq(strlen(cut), sizeof cut - 1);
    ck_assert(strncmp(cut, full, sizeof cut - 1) == 0);
    ck_assert_int_ne(fbf_body_create_ex(&def, &b, none, 0), FBF_OK);
    ck_assert_int_eq(none[0], 'x'); /* size 0: nothing written */
    fbf_mesh_free(&m);
}
END_TEST

typedef struct to_mesh_case {
    const fbf_body *b;
    const double *x; /* the body's positions */
} to_mesh_case;

static fbf_status to_mesh_attempt(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    const to_mesh_case *c = ctx;
    fbf_mesh m;
    fbf_status st = fbf_body_to_mesh(c->b, a, &m);
    (void)state;
    if (st != FBF_OK) {
        ck_assert(m.positions == NULL && m.triangles == NULL && m.vertex_count == 0);
        return st;
    }
    ck_assert(memcmp(m.positions, c->x, 3 * (size_t)m.vertex_count * sizeof(double)) == 0);
    fbf_mesh_free(&m);
    return FBF_OK;
}

/* The body's triangles, fixed axes and deformed shape read back: a deformed body saved as a mesh
 * is its positions and the triangles given at create (bit for bit), and a failed allocation
 * leaves the output zeroed. */
START_TEST(body_reads_back_as_a_mesh)
{
    fbf_mesh m, out;
    fbf_body_def def;
    fbf_body *b;
    to_mesh_case c;
    double *x;
    unsigned *axes;
    int i, tri[3 * 80];
    const double g[3] = {0.0, 0.0, -1.0};
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_eq(m.triangle_count, 80);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(b, 0, FBF_AXIS_X | FBF_AXIS_Z), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
    ck_assert_int_eq(fbf_body_triangle_count(b), 80);
    ck_assert_int_eq(fbf_body_triangle_count(NULL), 0);
    ck_assert_int_eq(fbf_body_get_triangles(b, tri), FBF_OK);
    ck_assert(memcmp(tri, m.triangles, sizeof tri) == 0);
    axes = calloc((size_t)m.vertex_count, sizeof *axes);
    x = calloc(3 * (size_t)m.vertex_count, sizeof *x);
    ck_assert(axes && x);
    ck_assert_int_eq(fbf_body_get_fixed(b, axes), FBF_OK);
    for (i = 0; i < m.vertex_count; i++) {
        const unsigned want = i == 0 ? FBF_AXIS_X | FBF_AXIS_Z
                                     : m.positions[3 * i + 2] >= 0.8 ? FBF_AXIS_ALL : 0u;
        ck_assert_uint_eq(axes[i], want);
    }
    ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
    ck_assert_int_eq(fbf_body_to_mesh(b, NULL, &out), FBF_OK);
    ck_assert_int_eq(out.vertex_count, m.vertex_count);
    ck_assert(memcmp(out.triangles, m.triangles, sizeof tri) == 0);
    ck_assert(memcmp(out.positions, x, 3 * (size_t)m.vertex_count * sizeof *x) == 0);
    ck_assert(memcmp(out.positions, m.positions, 3 * (size_t)m.vertex_count * sizeof *x) != 0);
    fbf_mesh_free(&out);
    c.b = b, c.x = x;
    ck_assert_int_eq(for_each_failing_allocation(to_mesh_attempt, &c, 2), 2);
    ck_assert_int_eq(fbf_body_get_triangles(NULL, tri), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_triangles(b, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_fixed(b, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_to_mesh(NULL, NULL, &out), FBF_E_INVALID_ARGUMENT);
    ck_assert(out.positions == NULL);
    ck_assert_int_eq(fbf_body_to_mesh(b, NULL, NULL), FBF_E_INVALID_ARGUMENT);
    free(axes);
    free(x);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

Suite *body_suite(void)
{
    Suite *s = suite_create("body");
    TCase *t = tcase_create("body");
    tcase_add_test(t, sphere_api_matches_paper_layer);
    tcase_add_test(t, sphere_nonlinear_matches_paper_layer);
    tcase_add_test(t, refixed_vertex_counts_from_rest);
    tcase_add_test(t, force_moves_its_vertex);
    tcase_add_test(t, far_from_origin_same_as_at_origin);
    tcase_add_test(t, one_step_of_ten_equals_ten_steps_of_one);
    tcase_add_test(t, linear_mode_factors_once);
    tcase_add_test(t, decompression_returns_near_rest);
    tcase_add_test(t, volume_is_kept_to_first_order);
    tcase_add_test(t, nonlinear_strain_law);
    tcase_add_test(t, prescribed_displacement_moves_support);
    tcase_add_test(t, reset_and_read_outs);
    tcase_add_test(t, failed_step_keeps_linear_factors);
    tcase_add_test(t, version_query);
    tcase_add_test(t, version_string_matches_number);
    tcase_add_test(t, bad_young_law_is_named);
    tcase_add_test(t, error_buffers_truncate_as_documented);
    tcase_add_test(t, body_reads_back_as_a_mesh);
    tcase_set_timeout(t, 120);
    suite_add_tcase(s, t);
    return s;
}
