/* The paper's cases through the paper layer: the rectangle (Eq. 8) and the sphere. */
#include "cases.h"
#include "helpers.h"
#include "suites.h"

#include <math.h>

static void solve(fbf_paper *p)
{
    ck_assert_int_eq(fbf_vector_A(p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(p), FBF_OK);
    ck_assert_int_eq(fbf_matrix_A(p), FBF_OK);
    ck_assert_int_eq(fbf_vector_B(p), FBF_OK);
    ck_assert_int_eq(fbf_lu_decompose(p->A, p->n, p->indx, NULL), FBF_OK);
    ck_assert_int_eq(fbf_lu_backsubstitute(p->A, p->n, p->indx, p->B), FBF_OK);
}

START_TEST(rectangle_matrix_entries)
{
    /* Eq. 6 with N - 1 = 3, |S| = 35: w = 360 * 35 / (3 |s_i - s_j|) = 140, 105, 84 for the
     * lengths 30, 40, 50. Row 3 (vertex 3, x): neighbours 4 (30 apart), 2 (40), 1 (50). */
    fbf_paper p;
    paper_rectangle(&p);
    ck_assert_int_eq(fbf_vector_A(&p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(&p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(&p), FBF_OK);
    ck_assert_int_eq(fbf_matrix_A(&p), FBF_OK);
    ck_assert_double_eq_tol(p.A[3][4], -140.0, 1e-12);
    ck_assert_double_eq_tol(p.A[3][2], -105.0, 1e-12);
    ck_assert_double_eq_tol(p.A[3][1], -84.0, 1e-12);
    ck_assert_double_eq_tol(p.A[3][3], 329.0, 1e-12);
    ck_assert_double_eq_tol(p.A[3][9], -28.0, 1e-12);  /* -S_3,x */
    ck_assert_double_eq_tol(p.A[9][3 + 4], 21.0, 1e-12); /* S_3,y in the volume row */
    ck_assert_double_eq(p.A[1][1], 1e9); /* fixed */
    ck_assert_double_eq(p.A[9][9], 0.0);
    fbf_paper_free(&p);
}
END_TEST

START_TEST(rectangle_result)
{
    fbf_paper p;
    int i;
    paper_rectangle(&p);
    solve(&p);
    /* Right corners end at x = 11, upper corners at y = 25.333..., P = -32 (docs/method.md). */
    ck_assert_double_eq_tol(p.X[2] + p.B[2], 11.0, 1e-5);
    ck_assert_double_eq_tol(p.X[3] + p.B[3], 11.0, 1e-5);
    ck_assert_double_eq_tol(p.Y[3] + p.B[3 + 4], 20.0 + 16.0 / 3.0, 1e-5);
    ck_assert_double_eq_tol(p.Y[4] + p.B[4 + 4], 20.0 + 16.0 / 3.0, 1e-5);
    ck_assert_double_eq_tol(p.B[9], -32.0, 1e-5);
    for (i = 1; i <= 8; i++)
        if (p.Fixed[i]) ck_assert_double_lt(fabs(p.B[i]), 1e-5);
    /* The penalty leaves a small but nonzero motion (B / 10^9 scale), as the paper's choice. */
    ck_assert_double_gt(fabs(p.B[1]) + fabs(p.B[5]) + fabs(p.B[6]), 1e-9);
    fbf_paper_free(&p);
}
END_TEST

START_TEST(rectangle_without_fixes_is_singular)
{
    fbf_paper p;
    paper_rectangle(&p);
    p.Fixed[1] = p.Fixed[5] = p.Fixed[6] = 0;
    ck_assert_int_eq(fbf_vector_A(&p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(&p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(&p), FBF_OK);
    ck_assert_int_eq(fbf_matrix_A(&p), FBF_OK);
    ck_assert_int_eq(fbf_lu_decompose(p.A, p.n, p.indx, NULL), FBF_E_SINGULAR);
    fbf_paper_free(&p);
}
END_TEST

START_TEST(matrix_A_rejects_bad_constants)
{
    fbf_paper p;
    paper_rectangle(&p);
    ck_assert_int_eq(fbf_vector_A(&p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(&p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(&p), FBF_OK);
    p.Yx = 0.0;
    ck_assert_int_eq(fbf_matrix_A(&p), FBF_E_INVALID_ARGUMENT);
    p.Yx = NAN;
    ck_assert_int_eq(fbf_matrix_A(&p), FBF_E_NOT_FINITE);
    p.Yx = 360.0;
    p.gamma = -1.0;
    ck_assert_int_eq(fbf_matrix_A(&p), FBF_E_INVALID_ARGUMENT);
    p.gamma = 0.0;
    p.gd = 1.0;
    p.GravityX = p.GravityY = 0.0;
    ck_assert_int_eq(fbf_vector_B(&p), FBF_E_INVALID_ARGUMENT);
    p.gd = INFINITY;
    ck_assert_int_eq(fbf_vector_B(&p), FBF_E_NOT_FINITE);
    fbf_paper_free(&p);
}
END_TEST

START_TEST(sphere_under_gravity)
{
    sphere_run r;
    int i, bottom = 0, free_count = 0;
    run_paper_sphere(10, &r);
    for (i = 0; i < r.N; i++) {
        double moved = sqrt(pow(r.positions[3 * i] - r.rest[3 * i], 2) +
                            pow(r.positions[3 * i + 1] - r.rest[3 * i + 1], 2) +
                            pow(r.positions[3 * i + 2] - r.rest[3 * i + 2], 2));
        if (r.fixed[i]) ck_assert_double_le(moved, 1e-5);
        else free_count++;
        if (r.rest[3 * i + 2] < r.rest[3 * bottom + 2]) bottom = i;
    }
    ck_assert_int_gt(free_count, 100);
    ck_assert_double_lt(r.positions[3 * bottom + 2], r.rest[3 * bottom + 2] - 1e-3);
    ck_assert_double_le(r.worst_volume_row, 1e-12);
    ck_assert(isfinite(r.pressure));
}
END_TEST

Suite *paper_suite(void)
{
    Suite *s = suite_create("paper");
    TCase *t = tcase_create("paper");
    tcase_add_test(t, rectangle_matrix_entries);
    tcase_add_test(t, rectangle_result);
    tcase_add_test(t, rectangle_without_fixes_is_singular);
    tcase_add_test(t, matrix_A_rejects_bad_constants);
    tcase_add_test(t, sphere_under_gravity);
    tcase_set_timeout(t, 60);
    suite_add_tcase(s, t);
    return s;
}
