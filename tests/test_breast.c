/* The paper's breast study (Eq. 9) on a generated dome: with the paper's scheme the residual of
 * compressing and releasing in n steps falls at least 5x per tenfold n, and n = 1 gives 1 % to
 * 10 %; with fiberfluid's (linear mode's loads on the rest shape) it is rounding for every n. */
#include "breast_study.h"
#include "suites.h"

#include <math.h>

START_TEST(dome_is_a_valid_breast_mesh)
{
    fbf_mesh m;
    int i, base = 0;
    ck_assert_int_eq(fbf_mesh_dome(18, 6, 0.07, 0.07, NULL, &m), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 200);
    ck_assert_int_eq(m.triangle_count, 396); /* the paper's breast has 402 */
    for (i = 0; i < m.vertex_count; i++) base += m.positions[3 * i + 2] == 0.0;
    ck_assert_int_eq(base, 18 * 6 + 1);
    fbf_mesh_free(&m);
    ck_assert_int_eq(fbf_mesh_dome(2, 6, 1, 1, NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_dome(18, 6, -1, 1, NULL, &m), FBF_E_INVALID_ARGUMENT);
}
END_TEST

/* The paper's scheme: first order, as the paper prints (3 %, 0.3 %, 0.03 %). */
START_TEST(eq9_residual_converges_first_order)
{
    breast_params prm = breast_default_params();
    double r1, r10, r100, largest;
    prm.paper_scheme = 1;
    ck_assert_int_eq(breast_study(&prm, 1, &r1, NULL, NULL, &largest), FBF_OK);
    ck_assert_int_eq(breast_study(&prm, 10, &r10, NULL, NULL, NULL), FBF_OK);
    ck_assert_int_eq(breast_study(&prm, 100, &r100, NULL, NULL, NULL), FBF_OK);
    ck_assert_double_ge(r1, 0.01);
    ck_assert_double_le(r1, 0.10);
    ck_assert_double_ge(r1 / r10, 5.0);
    ck_assert_double_ge(r10 / r100, 5.0);
    ck_assert_double_gt(largest, 0.005); /* a real compression: millimetres, not nanometres */
}
END_TEST

/* fiberfluid's scheme (exact volume, midpoint steps; linear mode's loads on the rest shape,
 * issue 20): compressing and releasing returns to rest for every n (measured 9.2e-17, 2.7e-17,
 * 8.2e-17 of the diagonal; 0.5.0, whose loads followed the shape: 2.9 %, 2.2e-3 %, 2.1e-6 %),
 * and the compressed shape does not depend on n (largest displacement 36.4 mm for n = 1 and
 * 10; the paper's scheme: 35.4 mm at n = 1, 26.2 mm at n = 10 and 100). */
START_TEST(eq9_residual_is_rounding_in_linear_mode)
{
    const breast_params prm = breast_default_params();
    double r1, r10, r100, largest1, largest10;
    ck_assert_int_eq(breast_study(&prm, 1, &r1, NULL, NULL, &largest1), FBF_OK);
    ck_assert_int_eq(breast_study(&prm, 10, &r10, NULL, NULL, &largest10), FBF_OK);
    ck_assert_int_eq(breast_study(&prm, 100, &r100, NULL, NULL, NULL), FBF_OK);
    ck_assert_double_le(r1, 1e-14);
    ck_assert_double_le(r10, 1e-14);
    ck_assert_double_le(r100, 1e-14);
    ck_assert_double_gt(largest10, 0.005);
    ck_assert_double_le(fabs(largest1 - largest10), 1e-12 * largest10);
}
END_TEST

Suite *breast_suite(void)
{
    Suite *s = suite_create("breast");
    TCase *t = tcase_create("breast");
    tcase_add_test(t, dome_is_a_valid_breast_mesh);
    tcase_add_test(t, eq9_residual_converges_first_order);
    tcase_add_test(t, eq9_residual_is_rounding_in_linear_mode);
    tcase_set_timeout(t, 120);
    suite_add_tcase(s, t);
    return s;
}
