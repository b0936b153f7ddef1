/* fbf_lu_decompose, fbf_lu_backsubstitute, fbf_matrix_alloc and fbf_matrix_free (paper.h). */
#include "fiberfluid/paper.h"
#include "helpers.h"
#include "lu.h"
#include "suites.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

enum { VERSIONS = 3 };

/* ---- helpers --------------------------------------------------------------------------------- */

static int *new_indx(int n)
{
    int *p = calloc((size_t)n + 1, sizeof *p);
    ck_assert_ptr_nonnull(p);
    return p;
}

/* Uniform entries in [-1, 1): well conditioned enough for the residual bound, and partial
 * pivoting really swaps rows. */
static void fill_random(double **a, int n, unsigned long long seed)
{
    int i, j;
    for (i = 1; i <= n; i++)
        for (j = 1; j <= n; j++) a[i][j] = test_uniform(&seed);
}

/* Factors a copy of a0 with `version`, solves for b and checks the residual bound. Returns 0
 * when the version is not available here. */
static int check_solve(double **a0, int n, int version, const double *b)
{
    double **a = test_new_matrix(n);
    double *x = test_new_vector(n);
    int *indx = new_indx(n);
    double d = 0.0;
    fbf_status s;

    test_copy_matrix(a, a0, n);
    s = fbf__lu_decompose_version(a, n, indx, &d, version);
    if (s == FBF_E_UNSUPPORTED) {
        fbf_matrix_free(a, NULL);
        free(x);
        free(indx);
        return 0;
    }
    ck_assert_int_eq(s, FBF_OK);
    ck_assert(d == 1.0 || d == -1.0);
    memcpy(x, b, ((size_t)n + 1) * sizeof *x);
    ck_assert_int_eq(fbf_lu_backsubstitute(a, n, indx, x), FBF_OK);
    ck_assert_double_le(test_relative_residual(a0, n, x, b), 1e-12);
    fbf_matrix_free(a, NULL);
    free(x);
    free(indx);
    return 1;
}

/* ---- solutions ------------------------------------------------------------------------------- */

/* Sizes across the edges of the panels (8 columns), of the register tiles (6 or 8 rows; 4, 8 or
 * 16 columns), of the row and trsm column blocks (256); test_random_large crosses the depth
 * block (256). */
static const int sizes[] = {1, 2, 3, 7, 8, 9, 17, 31, 64, 65, 100, 257, 513};

START_TEST(test_random_every_version)
{
    const int n = sizes[_i];
    double **a0 = test_new_matrix(n);
    double *b = test_new_vector(n);
    int v, ran = 0;

    fill_random(a0, n, 1000u + (unsigned)n);
    test_fill_vector(b, n, 2000u + (unsigned)n);
    for (v = 0; v <= VERSIONS; v++) ran += check_solve(a0, n, v, b);
    ck_assert_int_ge(ran, 2); /* automatic and baseline exist everywhere */
    fbf_matrix_free(a0, NULL);
    free(b);
}
END_TEST

/* Left half wider than the depth block: the update runs several depth blocks. */
START_TEST(test_random_large)
{
    const int n = 600;
    double **a0 = test_new_matrix(n);
    double *b = test_new_vector(n);
    fill_random(a0, n, 77u);
    test_fill_vector(b, n, 78u);
    ck_assert_int_eq(check_solve(a0, n, 0, b), 1);
    fbf_matrix_free(a0, NULL);
    free(b);
}
END_TEST

/* P A = L U entry by entry, with P the swaps indx[1..n] applied in order (NR convention). */
START_TEST(test_factors_reproduce_matrix)
{
    const int n = 70;
    double **a0 = test_new_matrix(n), **a = test_new_matrix(n), **pa = test_new_matrix(n);
    int *indx = new_indx(n);
    double d, sign = 1.0;
    int i, j, k;

    fill_random(a0, n, 5u);
    test_copy_matrix(a, a0, n);
    test_copy_matrix(pa, a0, n);
    ck_assert_int_eq(fbf_lu_decompose(a, n, indx, &d), FBF_OK);
    for (i = 1; i <= n; i++) {
        ck_assert_int_ge(indx[i], i);
        ck_assert_int_le(indx[i], n);
        if (indx[i] != i) {
            double *t = pa[i];
            pa[i] = pa[indx[i]];
            pa[indx[i]] = t;
            sign = -sign;
        }
    }
    ck_assert(d == sign);
    for (i = 1; i <= n; i++)
        for (j = 1; j <= n; j++) {
            double lu = 0.0;
            for (k = 1; k <= (i < j ? i : j); k++) lu += (k == i ? 1.0 : a[i][k]) * a[k][j];
            ck_assert_double_eq_tol(lu, pa[i][j], 1e-13);
        }
    for (i = 2; i <= n; i++) /* |L| <= 1 with partial pivoting */
        for (j = 1; j < i; j++) ck_assert_double_le(fabs(a[i][j]), 1.0);
    fbf_matrix_free(pa, NULL); /* row 0, the block, was never swapped */
    fbf_matrix_free(a0, NULL);
    fbf_matrix_free(a, NULL);
    free(indx);
}
END_TEST

/* a[1][1] = 0 and every diagonal entry 0: no solution without row swaps. */
START_TEST(test_pivoting_required)
{
    static const double p[4][4] = {{0, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}, {0, 1, 0, 0}};
    const int n = 40;
    double **a = test_new_matrix(3), **big0 = test_new_matrix(n);
    double *x = test_new_vector(n), *b = test_new_vector(n);
    int *indx = new_indx(n);
    unsigned long long seed = 9u;
    int i, j;

    for (i = 1; i <= 3; i++)
        for (j = 1; j <= 3; j++) a[i][j] = p[i][j];
    x[1] = 1.0, x[2] = 2.0, x[3] = 3.0; /* a x = (x2, x3, x1) */
    ck_assert_int_eq(fbf_lu_decompose(a, 3, indx, NULL), FBF_OK);
    ck_assert_int_eq(fbf_lu_backsubstitute(a, 3, indx, x), FBF_OK);
    ck_assert_double_eq(x[1], 3.0);
    ck_assert_double_eq(x[2], 1.0);
    ck_assert_double_eq(x[3], 2.0);

    for (i = 1; i <= n; i++) /* large anti-diagonal, zero diagonal */
        for (j = 1; j <= n; j++)
            big0[i][j] = i == j ? 0.0 : (i + j == n + 1 ? 10.0 : 0.1 * test_uniform(&seed));
    test_fill_vector(b, n, 10u);
    ck_assert_int_eq(check_solve(big0, n, 0, b), 1);
    fbf_matrix_free(a, NULL);
    fbf_matrix_free(big0, NULL);
    free(x);
    free(b);
    free(indx);
}
END_TEST

/* 100 right-hand sides against one factorization, which they leave unchanged. */
START_TEST(test_many_right_hand_sides)
{
    const int n = 120;
    double **a0 = test_new_matrix(n), **a = test_new_matrix(n), **f = test_new_matrix(n);
    double *b = test_new_vector(n), *x = test_new_vector(n);
    int *indx = new_indx(n);
    int r, i;

    fill_random(a0, n, 31u);
    test_copy_matrix(a, a0, n);
    ck_assert_int_eq(fbf_lu_decompose(a, n, indx, NULL), FBF_OK);
    test_copy_matrix(f, a, n);
    for (r = 0; r < 100; r++) {
        test_fill_vector(b, n, 500u + (unsigned)r);
        memcpy(x, b, ((size_t)n + 1) * sizeof *x);
        ck_assert_int_eq(fbf_lu_backsubstitute(a, n, indx, x), FBF_OK);
        ck_assert_double_le(test_relative_residual(a0, n, x, b), 1e-12);
    }
    for (i = 0; i <= n; i++)
        ck_assert(memcmp(a[i], f[i], ((size_t)n + 1) * sizeof(double)) == 0);
    fbf_matrix_free(a0, NULL);
    fbf_matrix_free(a, NULL);
    fbf_matrix_free(f, NULL);
    free(b);
    free(x);
    free(indx);
}
END_TEST

/* Row 0 and column 0 are neither read nor written. */
START_TEST(test_index_zero_untouched)
{
    const int n = 50;
    double **a = test_new_matrix(n), **ref = test_new_matrix(n);
    double *b = test_new_vector(n);
    int *indx = new_indx(n);
    int i;

    fill_random(a, n, 41u);
    test_copy_matrix(ref, a, n);
    for (i = 0; i <= n; i++) a[0][i] = a[i][0] = NAN; /* would make the scan fail if read */
    ck_assert_int_eq(fbf_lu_decompose(a, n, indx, NULL), FBF_OK);
    ck_assert_int_eq(fbf_lu_decompose(ref, n, indx, NULL), FBF_OK);
    for (i = 0; i <= n; i++) {
        ck_assert(isnan(a[0][i]) && isnan(a[i][0]));
        if (i > 0) ck_assert(memcmp(a[i] + 1, ref[i] + 1, (size_t)n * sizeof(double)) == 0);
    }
    b[0] = NAN;
    test_fill_vector(b, n, 42u);
    ck_assert_int_eq(fbf_lu_backsubstitute(a, n, indx, b), FBF_OK);
    ck_assert(isnan(b[0]));
    fbf_matrix_free(a, NULL);
    fbf_matrix_free(ref, NULL);
    free(b);
    free(indx);
}
END_TEST

/* ---- determinant sign ------------------------------------------------------------------------ */

START_TEST(test_determinant_sign)
{
    static const double m[4][4] = {{0, 0, 0, 0}, {0, 2, 1, 1}, {0, 4, -6, 0}, {0, -2, 7, 2}};
    double **a = test_new_matrix(3);
    int indx[4];
    double d = 0.0, det;
    int i, j;

    /* det = -16. Column 1 takes row 2 (one swap); column 2 then has 4 in rows 2 and 3 and keeps
     * the first (no swap); U = diag(4, 4, 1). */
    for (i = 1; i <= 3; i++)
        for (j = 1; j <= 3; j++) a[i][j] = m[i][j];
    ck_assert_int_eq(fbf_lu_decompose(a, 3, indx, &d), FBF_OK);
    ck_assert_int_eq(indx[1], 2);
    ck_assert_int_eq(indx[2], 2);
    ck_assert_int_eq(indx[3], 3);
    ck_assert_double_eq(d, -1.0);
    det = d * a[1][1] * a[2][2] * a[3][3];
    ck_assert_double_eq_tol(det, -16.0, 1e-12);

    /* a swap of two rows: d = -1, det = -1 */
    a[1][1] = 0, a[1][2] = 1, a[2][1] = 1, a[2][2] = 0;
    ck_assert_int_eq(fbf_lu_decompose(a, 2, indx, &d), FBF_OK);
    ck_assert_double_eq(d, -1.0);
    ck_assert_double_eq(d * a[1][1] * a[2][2], -1.0);

    /* identity: no swap */
    a[1][1] = 1, a[1][2] = 0, a[2][1] = 0, a[2][2] = 1;
    ck_assert_int_eq(fbf_lu_decompose(a, 2, indx, &d), FBF_OK);
    ck_assert_double_eq(d, 1.0);
    fbf_matrix_free(a, NULL);
}
END_TEST

/* ---- row layout ------------------------------------------------------------------------------ */

/* Rows allocated one by one, in reverse address order: bit-for-bit the contiguous result. */
START_TEST(test_separate_rows)
{
    const int n = 137;
    double **c = test_new_matrix(n);
    double **s = test_new_separate_rows(n);
    double *xc = test_new_vector(n), *xs = test_new_vector(n);
    int *ic = new_indx(n), *is = new_indx(n);
    double dc, ds;
    int i;

    fill_random(c, n, 61u);
    for (i = 0; i <= n; i++) memcpy(s[i], c[i], ((size_t)n + 1) * sizeof(double));
    ck_assert_int_eq(fbf_lu_decompose(c, n, ic, &dc), FBF_OK);
    ck_assert_int_eq(fbf_lu_decompose(s, n, is, &ds), FBF_OK);
    ck_assert(dc == ds);
    for (i = 1; i <= n; i++) {
        ck_assert_int_eq(ic[i], is[i]);
        ck_assert(memcmp(c[i] + 1, s[i] + 1, (size_t)n * sizeof(double)) == 0);
    }
    test_fill_vector(xc, n, 62u);
    memcpy(xs, xc, ((size_t)n + 1) * sizeof *xs);
    ck_assert_int_eq(fbf_lu_backsubstitute(c, n, ic, xc), FBF_OK);
    ck_assert_int_eq(fbf_lu_backsubstitute(s, n, is, xs), FBF_OK);
    ck_assert(memcmp(xc + 1, xs + 1, (size_t)n * sizeof(double)) == 0);
    test_free_rows(s, n);
    fbf_matrix_free(c, NULL);
    free(xc);
    free(xs);
    free(ic);
    free(is);
}
END_TEST

/* ---- failures -------------------------------------------------------------------------------- */

static fbf_status decompose_copy(double **a0, int n, int version)
{
    double **a = test_new_matrix(n);
    int *indx = new_indx(n);
    double d;
    fbf_status s;
    test_copy_matrix(a, a0, n);
    s = fbf__lu_decompose_version(a, n, indx, &d, version);
    fbf_matrix_free(a, NULL);
    free(indx);
    return s;
}

/* Factoring a copy of a0 gives `expected` in every available version. */
static void expect_status(double **a0, int n, fbf_status expected)
{
    int v;
    for (v = 0; v <= VERSIONS; v++) {
        fbf_status s = decompose_copy(a0, n, v);
        if (s != FBF_E_UNSUPPORTED) ck_assert_int_eq(s, expected);
    }
}

START_TEST(test_singular_equal_rows)
{
    static const int ns[] = {2, 10, 100};
    size_t k;
    for (k = 0; k < sizeof ns / sizeof ns[0]; k++) {
        const int n = ns[k];
        double **a = test_new_matrix(n);
        fill_random(a, n, 71u);
        memcpy(a[n / 2 + 1] + 1, a[1] + 1, (size_t)n * sizeof(double));
        expect_status(a, n, FBF_E_SINGULAR);
        fbf_matrix_free(a, NULL);
    }
}
END_TEST

START_TEST(test_singular_zero_column)
{
    static const int ns[] = {1, 10, 100};
    size_t k;
    int i;
    for (k = 0; k < sizeof ns / sizeof ns[0]; k++) {
        const int n = ns[k];
        double **a = test_new_matrix(n);
        fill_random(a, n, 81u);
        for (i = 1; i <= n; i++) a[i][(n + 1) / 2] = 0.0;
        expect_status(a, n, FBF_E_SINGULAR);
        fill_random(a, n, 82u); /* the last column too */
        for (i = 1; i <= n; i++) a[i][n] = 0.0;
        expect_status(a, n, FBF_E_SINGULAR);
        fbf_matrix_free(a, NULL);
    }
}
END_TEST

/* The threshold |pivot| <= n * DBL_EPSILON * max|column| is relative to the pivot's column. */
START_TEST(test_singular_threshold)
{
    double **a = test_new_matrix(2);
    a[1][1] = a[1][2] = a[2][1] = 1.0;
    a[2][2] = 1.0 + DBL_EPSILON; /* pivot eps after elimination: below 2 eps * 1 */
    expect_status(a, 2, FBF_E_SINGULAR);
    a[1][1] = a[1][2] = a[2][1] = 1.0;
    a[2][2] = 1.0 + 1e-10;
    expect_status(a, 2, FBF_OK);
    a[1][2] = a[2][1] = 0.0;
    a[1][1] = 1e9, a[2][2] = 1e-6; /* a small pivot in a column of small entries is real */
    expect_status(a, 2, FBF_OK);
    a[1][1] = 1e-300, a[2][2] = 1e-300; /* tiny but perfectly conditioned */
    expect_status(a, 2, FBF_OK);
    a[1][1] = a[2][2] = 0.0; /* the zero matrix */
    expect_status(a, 2, FBF_E_SINGULAR);
    fbf_matrix_free(a, NULL);
}
END_TEST

START_TEST(test_not_finite)
{
    const int n = 30;
    double **a = test_new_matrix(n);
    double *b = test_new_vector(n);
    int *indx = new_indx(n);

    fill_random(a, n, 91u);
    a[17][5] = NAN;
    expect_status(a, n, FBF_E_NOT_FINITE);
    a[17][5] = INFINITY;
    expect_status(a, n, FBF_E_NOT_FINITE);
    a[17][5] = -INFINITY;
    expect_status(a, n, FBF_E_NOT_FINITE);
    a[17][5] = 0.5;
    ck_assert_int_eq(fbf_lu_decompose(a, n, indx, NULL), FBF_OK);
    test_fill_vector(b, n, 92u);
    b[3] = NAN;
    ck_assert_int_eq(fbf_lu_backsubstitute(a, n, indx, b), FBF_E_NOT_FINITE);
    ck_assert(isnan(b[3])); /* b untouched */
    fbf_matrix_free(a, NULL);
    free(b);
    free(indx);
}
END_TEST

START_TEST(test_invalid_arguments)
{
    double **a = test_new_matrix(3);
    double *b = test_new_vector(3);
    int indx[4] = {0, 1, 2, 3};
    double *row;
    double d;

    a[1][1] = a[2][2] = a[3][3] = 1.0;
    ck_assert_int_eq(fbf_lu_decompose(NULL, 3, indx, &d), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_lu_decompose(a, 3, NULL, &d), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_lu_decompose(a, 0, indx, &d), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_lu_decompose(a, -1, indx, &d), FBF_E_INVALID_ARGUMENT);
    row = a[2];
    a[2] = NULL;
    ck_assert_int_eq(fbf_lu_decompose(a, 3, indx, &d), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_lu_backsubstitute(a, 3, indx, b), FBF_E_INVALID_ARGUMENT);
    a[2] = row;
    ck_assert_int_eq(fbf_lu_decompose(a, 3, indx, NULL), FBF_OK);

    ck_assert_int_eq(fbf_lu_backsubstitute(NULL, 3, indx, b), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_lu_backsubstitute(a, 3, NULL, b), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_lu_backsubstitute(a, 3, indx, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_lu_backsubstitute(a, 0, indx, b), FBF_E_INVALID_ARGUMENT);
    indx[2] = 1; /* a swap with an earlier row cannot come from fbf_lu_decompose */
    ck_assert_int_eq(fbf_lu_backsubstitute(a, 3, indx, b), FBF_E_INVALID_ARGUMENT);
    indx[2] = 4;
    ck_assert_int_eq(fbf_lu_backsubstitute(a, 3, indx, b), FBF_E_INVALID_ARGUMENT);
    indx[2] = 2;
    a[2][2] = 0.0; /* a zero on the diagonal of U: refused, never divided by */
    ck_assert_int_eq(fbf_lu_backsubstitute(a, 3, indx, b), FBF_E_SINGULAR);
    ck_assert_int_eq(fbf__lu_decompose_version(a, 3, indx, &d, 99), FBF_E_UNSUPPORTED);
    fbf_matrix_free(a, NULL);
    free(b);
}
END_TEST

/* ---- allocation ------------------------------------------------------------------------------ */

START_TEST(test_matrix_alloc_layout)
{
    const int n = 5;
    test_alloc state;
    fbf_allocator al;
    double **a;
    int i, j;

    memset(&state, 0, sizeof state);
    al = test_allocator(&state);
    a = fbf_matrix_alloc(n, &al);
    ck_assert_ptr_nonnull(a);
    ck_assert_int_eq(state.live, 2);
    for (i = 0; i <= n; i++) {
        if (i >= 1) { /* one block, rows of stride n + 1 rounded up to 8, column 1 aligned */
            ck_assert(a[i] == a[1] + (size_t)(i - 1) * ((n + 1 + 7) / 8 * 8));
            ck_assert_uint_eq((uintptr_t)(a[i] + 1) % 64, 0);
        }
        for (j = 0; j <= n; j++) ck_assert(a[i][j] == 0.0);
    }
    fbf_matrix_free(a, &al);
    ck_assert_int_eq(state.live, 0);
    ck_assert_uint_eq(state.live_bytes, 0);
    fbf_matrix_free(NULL, &al);
    ck_assert_ptr_null(fbf_matrix_alloc(0, &al));
    ck_assert_ptr_null(fbf_matrix_alloc(-3, NULL));
    ck_assert_int_eq(state.live, 0);
}
END_TEST

START_TEST(test_matrix_alloc_failure)
{
    test_matrix_case alloc10 = {fbf_matrix_alloc, 10};
    ck_assert_int_eq(for_each_failing_allocation(test_matrix_alloc_case, &alloc10, 2), 2);
}
END_TEST

Suite *lu_suite(void)
{
    Suite *s = suite_create("lu");
    TCase *solve = tcase_create("solve");
    TCase *fail = tcase_create("failures");
    TCase *alloc = tcase_create("alloc");

    tcase_set_timeout(solve, 60);
    tcase_add_loop_test(solve, test_random_every_version, 0,
                        (int)(sizeof sizes / sizeof sizes[0]));
    tcase_add_test(solve, test_random_large);
    tcase_add_test(solve, test_factors_reproduce_matrix);
    tcase_add_test(solve, test_pivoting_required);
    tcase_add_test(solve, test_many_right_hand_sides);
    tcase_add_test(solve, test_index_zero_untouched);
    tcase_add_test(solve, test_determinant_sign);
    tcase_add_test(solve, test_separate_rows);
    suite_add_tcase(s, solve);

    tcase_add_test(fail, test_singular_equal_rows);
    tcase_add_test(fail, test_singular_zero_column);
    tcase_add_test(fail, test_singular_threshold);
    tcase_add_test(fail, test_not_finite);
    tcase_add_test(fail, test_invalid_arguments);
    suite_add_tcase(s, fail);

    tcase_add_test(alloc, test_matrix_alloc_layout);
    tcase_add_test(alloc, test_matrix_alloc_failure);
    suite_add_tcase(s, alloc);
    return s;
}
