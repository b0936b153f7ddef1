/* fbf__cholesky_decompose, fbf__cholesky_solve, fbf__cholesky_solve_many (src/solver.h) and the
 * lower-triangle kernels they share with the LU (fbf__dense_update_lower). */
#include "fiberfluid/paper.h"
#include "helpers.h"
#include "cholesky.h"
#include "dense_kernels.h"
#include "suites.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

enum { VERSIONS = 3 }; /* 0 automatic, 1 baseline, 2 AVX2+FMA, 3 AVX-512 */

/* ---- helpers --------------------------------------------------------------------------------- */

/* M M^T + n I with M an n x R matrix uniform in [-1, 1): symmetric positive definite, well
 * conditioned, dense (R columns keep the tests fast). */
static void fill_gram(double **a, int n, unsigned long long seed)
{
    enum { R = 24 };
    double *m = malloc((size_t)n * R * sizeof *m);
    int i, j, k;

    ck_assert_ptr_nonnull(m);
    for (i = 0; i < n * R; i++) m[i] = test_uniform(&seed);
    for (i = 1; i <= n; i++)
        for (j = 1; j <= i; j++) {
            const double *u = m + (size_t)(i - 1) * R, *v = m + (size_t)(j - 1) * R;
            double s = i == j ? (double)n : 0.0;
            for (k = 0; k < R; k++) s += u[k] * v[k];
            a[i][j] = a[j][i] = s;
        }
    free(m);
}

/* A stiffness block like the project's: points s_i in the unit cube, a_ij = -1/|s_i - s_j|, a_ii
 * the sum of the weights of row i (a dense graph Laplacian, singular: a . 1 = 0) plus `fixed` on
 * every tenth diagonal entry (the fixed vertices; 0 leaves the Laplacian singular). */
static void fill_laplacian(double **a, int n, double fixed, unsigned long long seed)
{
    double *p = malloc(3 * (size_t)n * sizeof *p);
    int i, j;

    ck_assert_ptr_nonnull(p);
    for (i = 0; i < 3 * n; i++) p[i] = 0.5 * (test_uniform(&seed) + 1.0);
    for (i = 1; i <= n; i++) a[i][i] = i % 10 == 1 ? fixed : 0.0;
    for (i = 1; i <= n; i++)
        for (j = 1; j < i; j++) {
            const double *u = p + 3 * (i - 1), *v = p + 3 * (j - 1);
            const double w = 1.0 / sqrt((u[0] - v[0]) * (u[0] - v[0]) +
                                        (u[1] - v[1]) * (u[1] - v[1]) +
                                        (u[2] - v[2]) * (u[2] - v[2]));
            a[i][j] = a[j][i] = -w;
            a[i][i] += w;
            a[j][j] += w;
        }
    free(p);
}

/* The strict upper triangle set to `value`, which must stay: NaN shows a read (it would spread to
 * L), a number a write (x - y with y != 0 differs from x). */
static void poison_upper(double **a, int n, double value)
{
    int i, j;
    for (i = 1; i <= n; i++)
        for (j = i + 1; j <= n; j++) a[i][j] = value;
}

/* (Check records every assertion: the loops count, then assert once.) */
static void assert_upper_is(double *const *a, int n, double value)
{
    long bad = 0;
    int i, j;
    for (i = 1; i <= n; i++)
        for (j = i + 1; j <= n; j++) bad += isnan(value) ? !isnan(a[i][j]) : a[i][j] != value;
    ck_assert_int_eq(bad, 0);
}

/* (L L^T)_ij = a_ij for j <= i, within 4 (n+1) eps sqrt(a_ii a_jj) (the backward error bound of
 * Cholesky, whose |L| |L^T| is at most that), on every `step`-th row. */
static void assert_factor_reproduces(double *const *l, double *const *a, int n, int step)
{
    double worst = 0.0; /* largest error / bound */
    int i, j, k;
    for (i = 1; i <= n; i += step)
        for (j = 1; j <= i; j++) {
            double s = 0.0;
            for (k = 1; k <= j; k++) s += l[i][k] * l[j][k];
            worst = fmax(worst, fabs(s - a[i][j]) /
                                    (4.0 * (n + 1) * DBL_EPSILON * sqrt(a[i][i] * a[j][j])));
        }
    ck_assert_double_le(worst, 1.0);
}

/* Factors a copy of a0, its upper triangle set to `upper`, with `version`; NULL when the version
 * is not available here, else the factor (to be freed). */
static double **factor_copy(double *const *a0, int n, int version, double upper)
{
    double **l = test_new_matrix(n);
    fbf_status s;
    test_copy_matrix(l, a0, n);
    poison_upper(l, n, upper);
    s = fbf__cholesky_decompose_version(l, n, version);
    if (s == FBF_E_UNSUPPORTED) {
        fbf_matrix_free(l, NULL);
        return NULL;
    }
    ck_assert_int_eq(s, FBF_OK);
    assert_upper_is(l, n, upper);
    return l;
}

/* m right-hand sides b[k][1..n], each n+1 doubles. */
static double **new_rhs(int n, int m, unsigned long long seed)
{
    double **b = calloc((size_t)m, sizeof *b);
    int k;
    ck_assert_ptr_nonnull(b);
    for (k = 0; k < m; k++) {
        b[k] = test_new_vector(n);
        test_fill_vector(b[k], n, seed + (unsigned long long)k);
    }
    return b;
}

static void free_rhs(double **b, int m)
{
    int k;
    for (k = 0; k < m; k++) free(b[k]);
    free(b);
}

/* solve_many with `version` on copies of b[0..m-1]: each solution bit for bit that of
 * fbf__cholesky_solve_many_version on that vector alone, and a solution of a0 x = b. */
static void check_solve_many(double *const *a0, double *const *l, int n, double *const *b, int m,
                             int version)
{
    double **x = new_rhs(n, m, 0), *y = test_new_vector(n);
    int k;

    for (k = 0; k < m; k++) memcpy(x[k], b[k], ((size_t)n + 1) * sizeof(double));
    ck_assert_int_eq(fbf__cholesky_solve_many_version(l, n, x, m, version), FBF_OK);
    for (k = 0; k < m; k++) {
        memcpy(y, b[k], ((size_t)n + 1) * sizeof(double));
        ck_assert_int_eq(fbf__cholesky_solve_many_version(l, n, &y, 1, version), FBF_OK);
        ck_assert(memcmp(x[k] + 1, y + 1, (size_t)n * sizeof(double)) == 0);
        ck_assert_double_le(test_relative_residual(a0, n, x[k], b[k]), 1e-12);
    }
    free_rhs(x, m);
    free(y);
}

/* ---- factorization and solves ---------------------------------------------------------------- */

/* Sizes across the edges of the panels (8), the register tiles (4, 8, 16 columns; 6, 8 rows),
 * the row tiles of the solves (8, 2, 1), the row and depth blocks of the update (256). */
static const int sizes[] = {1, 2, 3, 7, 8, 9, 31, 64, 65, 100, 257, 513, 600};

/* Both kinds of matrices (only one of them beyond 257, for time), every version (automatic is
 * one of them, and the other tests use it): the factor reproduces A (every row up to 257,
 * sampled beyond), leaves the upper triangle alone, and solves; fbf__cholesky_solve and
 * solve_many agree with each other bit for bit. */
START_TEST(test_random_every_version)
{
    const int n = sizes[_i];
    double **a0 = test_new_matrix(n);
    double **b = new_rhs(n, 3, 2000u + (unsigned)n);
    double *x = test_new_vector(n);
    int kind, v, ran = 0;

    for (kind = 0; kind < 2; kind++) {
        if (n > 257 && kind != _i % 2) continue;
        if (kind == 0) fill_gram(a0, n, 1000u + (unsigned)n);
        else fill_laplacian(a0, n, FBF_PAPER_FIXED_DIAGONAL, 3000u + (unsigned)n);
        for (v = 1; v <= VERSIONS; v++) {
            double **l = factor_copy(a0, n, v, kind == 0 ? NAN : 1.0);
            if (!l) continue;
            ran++;
            assert_factor_reproduces(l, a0, n, n <= 257 ? 1 : 37);
            memcpy(x, b[0], ((size_t)n + 1) * sizeof *x);
            ck_assert_int_eq(fbf__cholesky_solve(l, n, x), FBF_OK);
            ck_assert_double_le(test_relative_residual(a0, n, x, b[0]), 1e-12);
            check_solve_many(a0, l, n, b, 3, v);
            fbf_matrix_free(l, NULL);
        }
    }
    ck_assert_int_ge(ran, 1); /* the baseline exists everywhere */
    fbf_matrix_free(a0, NULL);
    free_rhs(b, 3);
    free(x);
}
END_TEST

/* The automatic solves agree bit for bit with fbf__cholesky_solve, for numbers of right-hand
 * sides across the groups of the kernels (3) and of the passes (8), at a size that ends in a
 * partial tile of rows for every version (301 = 37 x 8 + 5, odd). */
START_TEST(test_solve_many_counts)
{
    static const int ms[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 13};
    const int n = 301;
    double **a0 = test_new_matrix(n), **l;
    double *y = test_new_vector(n);
    size_t t;
    int k, v;

    fill_laplacian(a0, n, FBF_PAPER_FIXED_DIAGONAL, 11u);
    l = factor_copy(a0, n, 0, NAN);
    for (t = 0; t < sizeof ms / sizeof ms[0]; t++) {
        const int m = ms[t];
        double **b = new_rhs(n, m, 100u * (unsigned)m), **x = new_rhs(n, m, 0);
        for (k = 0; k < m; k++) memcpy(x[k], b[k], ((size_t)n + 1) * sizeof(double));
        ck_assert_int_eq(fbf__cholesky_solve_many(l, n, x, m), FBF_OK);
        for (k = 0; k < m; k++) {
            memcpy(y, b[k], ((size_t)n + 1) * sizeof *y);
            ck_assert_int_eq(fbf__cholesky_solve(l, n, y), FBF_OK);
            ck_assert(memcmp(x[k] + 1, y + 1, (size_t)n * sizeof(double)) == 0);
            ck_assert_double_le(test_relative_residual(a0, n, x[k], b[k]), 1e-12);
        }
        for (v = 1; v <= VERSIONS && (m == 5 || m == 13); v++) /* each version on its own */
            if (fbf__dense_kernels_pick(v)) check_solve_many(a0, l, n, b, m, v);
        free_rhs(b, m);
        free_rhs(x, m);
    }
    fbf_matrix_free(a0, NULL);
    fbf_matrix_free(l, NULL);
    free(y);
}
END_TEST

/* A = L L^T with a known L of small integers: exact factor and solution. */
START_TEST(test_known_factor)
{
    static const double m[4][4] = {{0, 0, 0, 0}, {0, 4, 2, -2}, {0, 2, 10, 2}, {0, -2, 2, 6}};
    static const double f[4][4] = {{0, 0, 0, 0}, {0, 2, 0, 0}, {0, 1, 3, 0}, {0, -1, 1, 2}};
    double **a = test_new_matrix(3);
    double b[4] = {NAN, 4.0, 14.0, 6.0}; /* A (1, 1, 1) */
    int i, j;

    for (i = 1; i <= 3; i++)
        for (j = 1; j <= 3; j++) a[i][j] = m[i][j];
    ck_assert_int_eq(fbf__cholesky_decompose(a, 3), FBF_OK);
    for (i = 1; i <= 3; i++)
        for (j = 1; j <= 3; j++) {
            if (j <= i) ck_assert_double_eq_tol(a[i][j], f[i][j], 1e-15);
            else ck_assert_double_eq(a[i][j], m[i][j]); /* the upper triangle as it was */
        }
    ck_assert_int_eq(fbf__cholesky_solve(a, 3, b), FBF_OK);
    ck_assert(isnan(b[0]));
    for (i = 1; i <= 3; i++) ck_assert_double_eq_tol(b[i], 1.0, 1e-15);
    fbf_matrix_free(a, NULL);
}
END_TEST

/* Row 0 and column 0 are neither read nor written (NaN there would make the scan fail). */
START_TEST(test_index_zero_untouched)
{
    const int n = 50;
    double **a = test_new_matrix(n), **ref = test_new_matrix(n);
    double *b = test_new_vector(n), *c = test_new_vector(n);
    int i;

    fill_gram(a, n, 41u);
    test_copy_matrix(ref, a, n);
    for (i = 0; i <= n; i++) a[0][i] = a[i][0] = NAN;
    ck_assert_int_eq(fbf__cholesky_decompose(a, n), FBF_OK);
    ck_assert_int_eq(fbf__cholesky_decompose(ref, n), FBF_OK);
    for (i = 0; i <= n; i++) {
        ck_assert(isnan(a[0][i]) && isnan(a[i][0]));
        if (i > 0) ck_assert(memcmp(a[i] + 1, ref[i] + 1, (size_t)n * sizeof(double)) == 0);
    }
    test_fill_vector(b, n, 42u);
    memcpy(c, b, ((size_t)n + 1) * sizeof *c);
    b[0] = NAN;
    ck_assert_int_eq(fbf__cholesky_solve(a, n, b), FBF_OK);
    ck_assert_int_eq(fbf__cholesky_solve(ref, n, c), FBF_OK);
    ck_assert(isnan(b[0]));
    ck_assert(memcmp(b + 1, c + 1, (size_t)n * sizeof(double)) == 0);
    fbf_matrix_free(a, NULL);
    fbf_matrix_free(ref, NULL);
    free(b);
    free(c);
}
END_TEST

/* Factors the same matrix in c and in d (another storage of its lower triangle): the factors
 * and the solutions of a random b agree bit for bit. */
static void assert_same_factor_and_solve(double **c, double **d, int n, unsigned seed)
{
    double *xc = test_new_vector(n), *xd = test_new_vector(n);
    int i, same = 0;
    ck_assert_int_eq(fbf__cholesky_decompose(c, n), FBF_OK);
    ck_assert_int_eq(fbf__cholesky_decompose(d, n), FBF_OK);
    for (i = 1; i <= n; i++) same += memcmp(c[i] + 1, d[i] + 1, (size_t)i * sizeof(double)) == 0;
    ck_assert_int_eq(same, n);
    test_fill_vector(xc, n, seed);
    memcpy(xd, xc, ((size_t)n + 1) * sizeof *xd);
    ck_assert_int_eq(fbf__cholesky_solve(c, n, xc), FBF_OK);
    ck_assert_int_eq(fbf__cholesky_solve(d, n, xd), FBF_OK);
    ck_assert(memcmp(xc + 1, xd + 1, (size_t)n * sizeof(double)) == 0);
    free(xc);
    free(xd);
}

/* Rows allocated one by one, in reverse address order: bit for bit the contiguous result. */
START_TEST(test_separate_rows)
{
    const int n = 137;
    double **c = test_new_matrix(n);
    double **s = test_new_separate_rows(n);
    int i;

    fill_laplacian(c, n, FBF_PAPER_FIXED_DIAGONAL, 61u);
    for (i = 0; i <= n; i++) memcpy(s[i], c[i], ((size_t)n + 1) * sizeof(double));
    assert_same_factor_and_solve(c, s, n, 62u);
    test_free_rows(s, n);
    fbf_matrix_free(c, NULL);
}
END_TEST

/* fbf__lower_alloc: rows back to back, i doubles rounded up to 8 each, column 1 64-byte
 * aligned; factor and solves bit for bit those of the full matrix, for sizes across the tiles
 * of the solves (8 rows) and the panels; NULL for n < 1 and on a failed allocation. */
START_TEST(test_lower_storage)
{
    static const int ns[] = {1, 7, 8, 9, 65, 300};
    test_alloc state = {0, 0, 0, 0, 0};
    fbf_allocator a = test_allocator(&state);
    test_matrix_case lower10 = {fbf__lower_alloc, 10};
    size_t t;

    for (t = 0; t < sizeof ns / sizeof ns[0]; t++) {
        const int n = ns[t];
        double **c = test_new_matrix(n), **p = fbf__lower_alloc(n, &a);
        int i, laid_out = 0;

        ck_assert_ptr_nonnull(p);
        fill_laplacian(c, n, FBF_PAPER_FIXED_DIAGONAL, 70u + (unsigned)n);
        for (i = 1; i <= n; i++) {
            laid_out += (uintptr_t)(p[i] + 1) % 64 == 0 &&
                        (i == 1 || p[i] - p[i - 1] == (ptrdiff_t)((i + 6) / 8 * 8));
            memcpy(p[i] + 1, c[i] + 1, (size_t)i * sizeof(double));
        }
        ck_assert_int_eq(laid_out, n);
        assert_same_factor_and_solve(c, p, n, 71u);
        fbf_matrix_free(p, &a);
        fbf_matrix_free(c, NULL);
    }
    ck_assert_int_eq(state.live, 0);
    ck_assert_ptr_null(fbf__lower_alloc(0, &a));
    ck_assert_int_eq(for_each_failing_allocation(test_matrix_alloc_case, &lower10, 2), 2);
}
END_TEST

/* ---- the solve kernels, directly ------------------------------------------------------------ */

enum { KR = 8, KG = 8, KLEN = 72 }; /* rows, vectors, elements (1-based, 0 unused) */

typedef struct kernel_case {
    double row[KR][KLEN], vec[KG][KLEN], coef[KR * FBF__SOLVE_G], acc[KR * FBF__SOLVE_G * 8];
    const double *r[KR];
    double *x[KG];
} kernel_case;

static void kernel_case_fill(kernel_case *c, unsigned long long seed)
{
    int q, v, j;
    for (q = 0; q < KR; q++) {
        for (j = 0; j < KLEN; j++) c->row[q][j] = test_uniform(&seed) - 0.5;
        c->r[q] = c->row[q];
    }
    for (v = 0; v < KG; v++) {
        for (j = 0; j < KLEN; j++) c->vec[v][j] = test_uniform(&seed) - 0.5;
        c->x[v] = c->vec[v];
    }
    for (q = 0; q < KR * FBF__SOLVE_G; q++) c->coef[q] = test_uniform(&seed) - 0.5;
    for (q = 0; q < KR * FBF__SOLVE_G * 8; q++) c->acc[q] = 0.25; /* a start, and a sentinel */
}

/* One kernel call on a copy of c: dots into the copy's acc, or axpys on its vectors. */
static void kernel_call(const fbf__dense_kernels *k, const kernel_case *c, kernel_case *out,
                        int axpys, int q0, int nr, int v0, int g, int j0, int j1)
{
    int q, v;
    *out = *c;
    for (q = 0; q < KR; q++) out->r[q] = out->row[q];
    for (v = 0; v < KG; v++) out->x[v] = out->vec[v];
    if (axpys)
        fbf__dense_axpys(k, out->r + q0, nr, out->x + v0, j0, j1, g,
                         out->coef + FBF__SOLVE_G * q0 + v0);
    else
        fbf__dense_dots(k, out->r + q0, nr, out->x + v0, j0, j1, g,
                        out->acc + 8 * (FBF__SOLVE_G * q0 + v0));
}

/* The sum of the 8 partial sums of row q, vector v, less the start 8 x 0.25. */
static double kernel_dot(const kernel_case *c, int q, int v)
{
    double s = 0.0;
    int t;
    for (t = 0; t < 8; t++) s += c->acc[8 * (FBF__SOLVE_G * q + v) + t];
    return s - 2.0;
}

/* The largest error of the 8 partial sums of row q, vector v: partial sum t holds the products
 * at j0 + 8b + t of the full blocks, partial sum 0 also those of the last (j1 - j0) % 8. */
static double partial_sums_error(const kernel_case *c, const kernel_case *d, int q, int v,
                                 int j0, int j1)
{
    const int full = j0 + (j1 - j0) / 8 * 8;
    double want[8], err = 0.0;
    int j, t;
    for (t = 0; t < 8; t++) want[t] = 0.25;
    for (j = j0; j < j1; j++) want[j < full ? (j - j0) % 8 : 0] += c->row[q][j] * c->vec[v][j];
    for (t = 0; t < 8; t++)
        err = fmax(err, fabs(d->acc[8 * (FBF__SOLVE_G * q + v) + t] - want[t]));
    return err;
}

/* Against the plain sums: dots add r[q] . x[v] over [j0, j1) and nothing elsewhere; axpys
 * subtract the sum over q of y[q][v] r[q][j] inside [j0, j1) and change nothing outside. */
static void check_kernel_sums(const kernel_case *c, const kernel_case *d, const kernel_case *a,
                              int nr, int g, int j0, int j1)
{
    double err = 0.0;
    long touched = 0;
    int q, v, j;
    for (q = 0; q < KR; q++)
        for (v = 0; v < KG; v++) {
            double want = 0.0;
            if (q >= nr || v >= g) {
                touched += memcmp(d->acc + 8 * (FBF__SOLVE_G * q + v),
                                  c->acc + 8 * (FBF__SOLVE_G * q + v), 8 * sizeof(double)) != 0;
                continue;
            }
            for (j = j0; j < j1; j++) want += c->row[q][j] * c->vec[v][j];
            err = fmax(err, fabs(kernel_dot(d, q, v) - want));
            err = fmax(err, partial_sums_error(c, d, q, v, j0, j1));
        }
    for (v = 0; v < KG; v++)
        for (j = 0; j < KLEN; j++) {
            double want = c->vec[v][j];
            if (v >= g || j < j0 || j >= j1) {
                touched += a->vec[v][j] != want;
                continue;
            }
            for (q = 0; q < nr; q++) want -= c->coef[FBF__SOLVE_G * q + v] * c->row[q][j];
            err = fmax(err, fabs(a->vec[v][j] - want));
        }
    ck_assert_double_le(err, 1e-13);
    ck_assert_int_eq(touched, 0);
}

/* fbf__dense_dots and fbf__dense_axpys of every version, for every number of rows (the version's
 * tile and the row-by-row fallback) and of vectors (groups of 3), on ranges with and without a
 * partial block: the plain sums, and each vector's results bit for bit those of a call with that
 * vector alone and with the rows one at a time (descending for axpys). */
START_TEST(test_solve_kernels)
{
    static const int ranges[][2] = {{1, 1}, {1, 9}, {1, 65}, {3, 20}, {5, 6}, {9, 70}};
    kernel_case *c = malloc(sizeof *c), *d = malloc(sizeof *d), *a = malloc(sizeof *a);
    kernel_case *e = malloc(sizeof *e);
    int version, nr, g, t, q, v, mismatches = 0, ran = 0;

    ck_assert(c && d && a && e);
    kernel_case_fill(c, 81u);
    for (version = 1; version <= VERSIONS; version++) {
        const fbf__dense_kernels *k = fbf__dense_kernels_pick(version);
        if (!k) continue;
        ran++;
        ck_assert_int_ge(fbf__dense_solve_rows(k), 1);
        ck_assert_int_le(fbf__dense_solve_rows(k), KR);
        for (t = 0; t < (int)(sizeof ranges / sizeof ranges[0]); t++)
            for (nr = 1; nr <= KR; nr++)
                for (g = 1; g <= KG; g++) {
                    const int j0 = ranges[t][0], j1 = ranges[t][1];
                    kernel_call(k, c, d, 0, 0, nr, 0, g, j0, j1);
                    kernel_call(k, c, a, 1, 0, nr, 0, g, j0, j1);
                    check_kernel_sums(c, d, a, nr, g, j0, j1);
                    for (v = 0; v < g; v++)
                        for (q = 0; q < nr; q++) { /* vector v alone, row q alone */
                            kernel_call(k, c, e, 0, q, 1, v, 1, j0, j1);
                            mismatches += memcmp(e->acc + 8 * (FBF__SOLVE_G * q + v),
                                                 d->acc + 8 * (FBF__SOLVE_G * q + v),
                                                 8 * sizeof(double)) != 0;
                        }
                    for (v = 0; v < g; v++) { /* vector v alone, rows one by one, descending */
                        *e = *c;
                        for (q = 0; q < KR; q++) e->r[q] = e->row[q];
                        for (q = 0; q < KG; q++) e->x[q] = e->vec[q];
                        for (q = nr - 1; q >= 0; q--)
                            fbf__dense_axpys(k, e->r + q, 1, e->x + v, j0, j1, 1,
                                             e->coef + FBF__SOLVE_G * q + v);
                        mismatches += memcmp(e->vec[v], a->vec[v], sizeof e->vec[v]) != 0;
                    }
                }
    }
    ck_assert_int_ge(ran, 1);
    ck_assert_int_eq(mismatches, 0);
    free(c);
    free(d);
    free(a);
    free(e);
}
END_TEST

/* fbf__dense_update_lower against the plain sum, every version, for ranges whose rows start
 * above the columns (the part above the diagonal is skipped), partial tiles, and a depth across
 * the depth block (256). The upper triangle is neither read nor written. */
START_TEST(test_update_lower)
{
    static const int r[][6] = {/* i0, i1, j0, j1, k0, k1 */
                               {20, 71, 20, 53, 1, 20},  {5, 40, 30, 60, 1, 30},
                               {33, 34, 33, 34, 2, 33},  {41, 300, 9, 37, 1, 9},
                               {281, 301, 281, 301, 1, 281}};
    const int n = 300;
    double **a0 = test_new_matrix(n), **a = test_new_matrix(n);
    unsigned long long seed = 5u;
    double err;
    size_t t;
    int v, i, j, k;

    for (i = 1; i <= n; i++)
        for (j = 1; j <= i; j++) a0[i][j] = test_uniform(&seed);
    for (v = 0; v <= 2 * VERSIONS + 1; v++) { /* each version with NaN, then 1 above */
        const fbf__dense_kernels *kern = fbf__dense_kernels_pick(v / 2);
        const double upper = v % 2 ? 1.0 : NAN;
        if (!kern) continue;
        poison_upper(a0, n, upper);
        for (t = 0; t < sizeof r / sizeof r[0]; t++) {
            test_copy_matrix(a, a0, n);
            fbf__dense_update_lower(kern, a, r[t][0], r[t][1], r[t][2], r[t][3], r[t][4],
                                    r[t][5]);
            err = 0.0;
            for (i = 1; i <= n; i++)
                for (j = 1; j <= i; j++) {
                    double s = a0[i][j];
                    if (i >= r[t][0] && i < r[t][1] && j >= r[t][2] && j < r[t][3])
                        for (k = r[t][4]; k < r[t][5]; k++) s -= a0[i][k] * a0[j][k];
                    err = fmax(err, fabs(a[i][j] - s)); /* NaN fails below */
                    if (isnan(a[i][j])) err = INFINITY;
                }
            ck_assert_double_le(err, 1e-12);
            assert_upper_is(a, n, upper);
        }
    }
    ck_assert_ptr_null(fbf__dense_kernels_pick(99));
    fbf_matrix_free(a0, NULL);
    fbf_matrix_free(a, NULL);
}
END_TEST

/* ---- failures -------------------------------------------------------------------------------- */

/* Factoring a copy of a0 gives `expected` in every available version. */
static void expect_status(double *const *a0, int n, fbf_status expected)
{
    double **a = test_new_matrix(n);
    int v;
    for (v = 0; v <= VERSIONS; v++) {
        fbf_status s;
        test_copy_matrix(a, a0, n);
        s = fbf__cholesky_decompose_version(a, n, v);
        if (s != FBF_E_UNSUPPORTED) ck_assert_int_eq(s, expected);
    }
    fbf_matrix_free(a, NULL);
}

/* A negative eigenvalue: a_kk lowered by 2 L_kk^2 turns pivot k (and no earlier one) into
 * -L_kk^2; for k = 1 the matrix has a negative diagonal entry. */
START_TEST(test_indefinite)
{
    static const int ns[] = {1, 9, 100, 300};
    size_t t;
    for (t = 0; t < sizeof ns / sizeof ns[0]; t++) {
        const int n = ns[t], ks[2] = {1, n / 2 + 1};
        double **a = test_new_matrix(n), **l;
        int q;
        fill_gram(a, n, 71u + (unsigned)n);
        l = factor_copy(a, n, 0, NAN);
        for (q = 0; q < 2; q++) {
            const int k = ks[q];
            const double keep = a[k][k];
            a[k][k] -= 2.0 * l[k][k] * l[k][k];
            expect_status(a, n, FBF_E_SINGULAR);
            a[k][k] = keep;
        }
        fbf_matrix_free(l, NULL);
        fbf_matrix_free(a, NULL);
    }
}
END_TEST

/* A zero row and column, the first, a middle or the last one. */
START_TEST(test_zero_row)
{
    static const int ns[] = {1, 10, 100};
    size_t t;
    int q, i;
    for (t = 0; t < sizeof ns / sizeof ns[0]; t++) {
        const int n = ns[t], ks[3] = {1, (n + 1) / 2, n};
        double **a0 = test_new_matrix(n), **a = test_new_matrix(n);
        fill_gram(a0, n, 81u);
        for (q = 0; q < 3; q++) {
            test_copy_matrix(a, a0, n);
            for (i = 1; i <= n; i++) a[ks[q]][i] = a[i][ks[q]] = 0.0;
            expect_status(a, n, FBF_E_SINGULAR);
        }
        fbf_matrix_free(a0, NULL);
        fbf_matrix_free(a, NULL);
    }
}
END_TEST

/* The stiffness block with no fixed vertex: a Laplacian, singular (the direction is free); the
 * last pivot is rounding noise. Every version up to 257, the automatic one at 600. */
START_TEST(test_laplacian_singular)
{
    static const int ns[] = {2, 3, 9, 64, 65, 257, 600};
    size_t t;
    for (t = 0; t < sizeof ns / sizeof ns[0]; t++) {
        const int n = ns[t];
        double **a = test_new_matrix(n);
        fill_laplacian(a, n, 0.0, 91u + (unsigned)n);
        if (n <= 257) expect_status(a, n, FBF_E_SINGULAR);
        else ck_assert_int_eq(fbf__cholesky_decompose(a, n), FBF_E_SINGULAR);
        fbf_matrix_free(a, NULL);
    }
}
END_TEST

/* The threshold: a pivot must exceed n eps max|a_jj| (of the whole diagonal). */
START_TEST(test_singular_threshold)
{
    double **a = test_new_matrix(2);
    a[1][1] = a[1][2] = a[2][1] = 1.0;
    a[2][2] = 1.0 + DBL_EPSILON; /* pivot eps: below 2 eps (1 + eps) */
    expect_status(a, 2, FBF_E_SINGULAR);
    a[2][2] = 1.0 + 1e-10;
    expect_status(a, 2, FBF_OK);
    a[1][2] = a[2][1] = 0.0;
    a[1][1] = 1e9, a[2][2] = 1e-7; /* relative to its own row: small beside 10^9 is fine */
    expect_status(a, 2, FBF_OK);
    a[1][1] = 1e9, a[1][2] = a[2][1] = 1e4;
    a[2][2] = (1e4 / sqrt(1e9)) * (1e4 / sqrt(1e9)); /* rank one: the pivot is rounding */
    expect_status(a, 2, FBF_E_SINGULAR);
    a[1][2] = a[2][1] = 0.0;
    a[1][1] = a[2][2] = 1e-300; /* tiny but perfectly conditioned */
    expect_status(a, 2, FBF_OK);
    a[1][1] = a[2][2] = 0.0; /* the zero matrix */
    expect_status(a, 2, FBF_E_SINGULAR);
    a[1][1] = a[2][2] = -1.0; /* negative definite */
    expect_status(a, 2, FBF_E_SINGULAR);
    fbf_matrix_free(a, NULL);
}
END_TEST

START_TEST(test_not_finite)
{
    static const double bad[3] = {NAN, INFINITY, -INFINITY};
    const int n = 30;
    double **a = test_new_matrix(n);
    double **b = new_rhs(n, 3, 92u);
    double *keep = test_new_vector(n);
    int q;

    fill_gram(a, n, 91u);
    for (q = 0; q < 3; q++) {
        const double low = a[17][5], last = a[n][n];
        a[17][5] = bad[q]; /* lower triangle */
        expect_status(a, n, FBF_E_NOT_FINITE);
        a[17][5] = low;
        a[n][n] = bad[q]; /* the last diagonal entry */
        expect_status(a, n, FBF_E_NOT_FINITE);
        a[n][n] = last;
    }
    a[5][17] = NAN; /* the upper triangle is not referenced */
    expect_status(a, n, FBF_OK);
    ck_assert_int_eq(fbf__cholesky_decompose(a, n), FBF_OK);

    b[1][3] = NAN; /* a solve refuses it and leaves every b as it was */
    memcpy(keep, b[0], ((size_t)n + 1) * sizeof *keep);
    ck_assert_int_eq(fbf__cholesky_solve(a, n, b[1]), FBF_E_NOT_FINITE);
    ck_assert_int_eq(fbf__cholesky_solve_many(a, n, b, 3), FBF_E_NOT_FINITE);
    ck_assert(isnan(b[1][3]));
    ck_assert(memcmp(keep, b[0], ((size_t)n + 1) * sizeof *keep) == 0);
    fbf_matrix_free(a, NULL);
    free_rhs(b, 3);
    free(keep);
}
END_TEST

/* A solution too large for a double: FBF_E_NOT_FINITE, not an infinity with FBF_OK. */
START_TEST(test_solve_overflow)
{
    double **l = test_new_matrix(1);
    double b[2] = {0.0, 1e200};
    l[1][1] = 1e-200; /* x = b / 1e-400 */
    ck_assert_int_eq(fbf__cholesky_solve(l, 1, b), FBF_E_NOT_FINITE);
    fbf_matrix_free(l, NULL);
}
END_TEST

START_TEST(test_invalid_arguments)
{
    double **a = test_new_matrix(3);
    double *b = test_new_vector(3), *row;
    double *bs[2];
    int v;

    bs[0] = b;
    bs[1] = NULL;
    a[1][1] = a[2][2] = a[3][3] = 1.0;
    ck_assert_int_eq(fbf__cholesky_decompose(NULL, 3), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_decompose(a, 0), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_decompose(a, -1), FBF_E_INVALID_ARGUMENT);
    row = a[2];
    a[2] = NULL;
    ck_assert_int_eq(fbf__cholesky_decompose(a, 3), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_solve(a, 3, b), FBF_E_INVALID_ARGUMENT);
    a[2] = row;
    ck_assert_int_eq(fbf__cholesky_decompose_version(a, 3, 99), FBF_E_UNSUPPORTED);
    ck_assert_int_eq(fbf__cholesky_decompose(a, 3), FBF_OK);

    ck_assert_int_eq(fbf__cholesky_solve(NULL, 3, b), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_solve(a, 3, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_solve(a, 0, b), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_solve_many(a, 3, NULL, 1), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_solve_many(a, 3, bs, 0), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_solve_many(a, 3, bs, -1), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_solve_many(a, 3, bs, 2), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_solve_many_version(a, 3, bs, 1, 99), FBF_E_UNSUPPORTED);
    for (v = 0; v < 3; v++) { /* a diagonal that is no Cholesky factor's: refused, never used */
        static const double diag[3] = {0.0, -1.0, NAN};
        a[2][2] = diag[v];
        b[1] = b[2] = b[3] = 1.0;
        ck_assert_int_eq(fbf__cholesky_solve(a, 3, b), FBF_E_SINGULAR);
        ck_assert(b[1] == 1.0 && b[2] == 1.0 && b[3] == 1.0);
    }
    a[2][2] = INFINITY;
    ck_assert_int_eq(fbf__cholesky_solve(a, 3, b), FBF_E_SINGULAR);
    fbf_matrix_free(a, NULL);
    free(b);
}
END_TEST

Suite *cholesky_suite(void)
{
    Suite *s = suite_create("cholesky");
    TCase *solve = tcase_create("solve");
    TCase *fail = tcase_create("failures");

    tcase_set_timeout(solve, 60);
    tcase_add_loop_test(solve, test_random_every_version, 0,
                        (int)(sizeof sizes / sizeof sizes[0]));
    tcase_add_test(solve, test_solve_many_counts);
    tcase_add_test(solve, test_known_factor);
    tcase_add_test(solve, test_index_zero_untouched);
    tcase_add_test(solve, test_separate_rows);
    tcase_add_test(solve, test_lower_storage);
    tcase_add_test(solve, test_update_lower);
    tcase_add_test(solve, test_solve_kernels);
    suite_add_tcase(s, solve);

    tcase_set_timeout(fail, 60);
    tcase_add_test(fail, test_indefinite);
    tcase_add_test(fail, test_zero_row);
    tcase_add_test(fail, test_laplacian_singular);
    tcase_add_test(fail, test_singular_threshold);
    tcase_add_test(fail, test_not_finite);
    tcase_add_test(fail, test_solve_overflow);
    tcase_add_test(fail, test_invalid_arguments);
    suite_add_tcase(s, fail);
    return s;
}
