/* The read-outs' get_ names (src/readout_names.c) against their old names, which stay as aliases
 * until 1.0 (fiberfluid.h, "Old names"): the same value on a real body, at rest, loaded, after a
 * failed call and for NULL. Doubles are compared bit for bit (NaN included). */
#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* Every pair of names gives the same answer on b (which may be NULL). */
static void check_pairs(const fbf_body *b)
{
    int v, n = fbf_body_vertex_count(b);
    ck_assert_int_eq(fbf_body_get_vertex_count(b), n);
    ck_assert_int_eq(fbf_body_get_triangle_count(b), fbf_body_triangle_count(b));
    ck_assert(fbf_body_get_fiber_count(b) == fbf_body_fiber_count(b));
    ck_assert(same_bits(fbf_body_get_pressure(b), fbf_body_pressure(b)));
    ck_assert(same_bits(fbf_body_get_volume(b), fbf_body_volume(b)));
    ck_assert(same_bits(fbf_body_get_rest_volume(b), fbf_body_rest_volume(b)));
    ck_assert(fbf_body_get_state_hash(b) == fbf_body_state_hash(b));
    ck_assert_ptr_nonnull(fbf_body_get_last_error(b));
    ck_assert_str_eq(fbf_body_get_last_error(b), fbf_body_last_error(b));
    for (v = -1; v <= n; v++) /* -1 and n: out of range */
        ck_assert_int_eq(fbf_body_get_fixed_axes(b, v), fbf_body_is_fixed(b, v));
}

/* The paper's sphere (icosphere 2) hung by its cap, z >= 0.8. */
static fbf_body *hung_sphere(fbf_mesh *m, double fiber_cutoff)
{
    fbf_body_def def;
    fbf_body *b = NULL;
    char err[FBF_ERROR_SIZE] = "";
    fbf_status st;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, m), FBF_OK);
    def = test_sphere_def(m, FBF_MODE_LINEAR);
    def.fiber_cutoff = fiber_cutoff;
    st = fbf_body_create_ex(&def, &b, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "create: %s (%s)", fbf_status_string(st), err);
    ck_assert_int_eq(test_fix_z_at_least(b, m, 0.8 - 1e-9), FBF_OK);
    return b;
}

START_TEST(null_body)
{
    check_pairs(NULL);
    ck_assert_int_eq(fbf_body_get_vertex_count(NULL), 0);
    ck_assert_int_eq(fbf_body_get_triangle_count(NULL), 0);
    ck_assert(fbf_body_get_fiber_count(NULL) == 0);
    ck_assert(isnan(fbf_body_get_pressure(NULL)));
    ck_assert(isnan(fbf_body_get_volume(NULL)));
    ck_assert(isnan(fbf_body_get_rest_volume(NULL)));
    ck_assert_int_eq(fbf_body_get_fixed_axes(NULL, 0), 0);
    ck_assert(fbf_body_get_state_hash(NULL) == 0);
    ck_assert(strlen(fbf_body_get_last_error(NULL)) > 0);
}
END_TEST

START_TEST(body_at_rest_and_loaded)
{
    const double down[3] = {0.0, 0.0, -1.0};
    fbf_mesh m;
    fbf_body *b = hung_sphere(&m, 0.0);
    uint64_t rest_hash;
    int v;
    check_pairs(b);
    ck_assert_int_eq(fbf_body_get_vertex_count(b), 162);
    ck_assert_int_eq(fbf_body_get_triangle_count(b), 320);
    ck_assert(fbf_body_get_fiber_count(b) == 162LL * 161 / 2);
    for (v = 0; v < m.vertex_count; v++)
        ck_assert_int_eq(fbf_body_get_fixed_axes(b, v),
                         m.positions[3 * v + 2] >= 0.8 - 1e-9 ? (int)FBF_AXIS_ALL : 0);
    ck_assert_str_eq(fbf_body_get_last_error(b), "");
    rest_hash = fbf_body_get_state_hash(b);
    ck_assert_int_eq(fbf_body_set_acceleration(b, down), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
    check_pairs(b);
    ck_assert(fbf_body_get_pressure(b) != 0.0 && isfinite(fbf_body_get_pressure(b)));
    ck_assert(fbf_body_get_state_hash(b) != rest_hash);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(after_a_failed_call)
{
    fbf_mesh m;
    fbf_body *b = hung_sphere(&m, 0.0);
    ck_assert_int_eq(fbf_body_fix(b, 1000, FBF_AXIS_ALL), FBF_E_INVALID_ARGUMENT);
    ck_assert(strlen(fbf_body_get_last_error(b)) > 0);
    ck_assert_ptr_eq(fbf_body_get_last_error(b), fbf_body_last_error(b));
    check_pairs(b);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* A cutoff makes the fiber count a real read (fewer than N(N-1)/2). */
START_TEST(fiber_count_with_a_cutoff)
{
    fbf_mesh m;
    fbf_body *b = hung_sphere(&m, 0.8);
    ck_assert(fbf_body_get_fiber_count(b) > 0 && fbf_body_get_fiber_count(b) < 162LL * 161 / 2);
    check_pairs(b);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

Suite *readout_names_suite(void)
{
    Suite *s = suite_create("readout_names");
    TCase *tc = tcase_create("get_names_equal_old_names");
    tcase_add_test(tc, null_body);
    tcase_add_test(tc, body_at_rest_and_loaded);
    tcase_add_test(tc, after_a_failed_call);
    tcase_add_test(tc, fiber_count_with_a_cutoff);
    suite_add_tcase(s, tc);
    return s;
}
