/* fbf__sparse_chol_* (CHOLMOD) and fbf__sparse_lu_* (KLU) of src/solver.h. Built without
 * SuiteSparse (SUITESPARSE=0), only the refusal FBF_E_UNSUPPORTED is tested. */
#include "helpers.h"
#include "sparse.h"
#include "suites.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef FBF_HAVE_SUITESPARSE
#define FBF_HAVE_SUITESPARSE 0
#endif

#if FBF_HAVE_SUITESPARSE

/* ---- helpers --------------------------------------------------------------------------------- */

/* Uniform in 0..n-1. */
static int index_below(unsigned long long *s, int n)
{
    int i = (int)((test_uniform(s) + 1.0) * 0.5 * n);
    return i < n ? i : n - 1;
}

/* A dense n-by-n matrix, column-major (a[i + j n]), with a pattern mask of the same layout. */
typedef struct dense {
    int n;
    double *a;
    unsigned char *mask;
} dense;

static dense dense_new(int n)
{
    dense d;
    d.n = n;
    d.a = calloc((size_t)n * (size_t)n, sizeof *d.a);
    d.mask = calloc((size_t)n * (size_t)n, 1);
    ck_assert_ptr_nonnull(d.a);
    ck_assert_ptr_nonnull(d.mask);
    return d;
}

static void dense_free(dense *d)
{
    free(d->a);
    free(d->mask);
}

static void set(dense *d, int i, int j, double v)
{
    d->a[i + (size_t)j * d->n] = v;
    d->mask[i + (size_t)j * d->n] = 1;
}

static void add(dense *d, int i, int j, double v)
{
    d->a[i + (size_t)j * d->n] += v;
    d->mask[i + (size_t)j * d->n] = 1;
}

/* Graph Laplacian of a random graph (`degree` random edges from each vertex, every pair when
 * degree >= n - 1) with weights in [0.1, 1.1), plus shift * [0.5, 1.5) on the diagonal. The
 * pattern depends on edge_seed only, the values on weight_seed too. shift > 0: SPD; 0: singular
 * (the constant vector is in the kernel); < 0: indefinite (for large enough |shift|). */
static dense laplacian(int n, int degree, unsigned long long edge_seed,
                       unsigned long long weight_seed, double shift)
{
    dense d = dense_new(n);
    int i, j, k;
    for (i = 0; i < n; i++) add(&d, i, i, shift * (1.0 + 0.5 * test_uniform(&weight_seed)));
    for (i = 0; i < n; i++)
        for (k = 0; k < (degree >= n - 1 ? n : degree); k++) {
            double w;
            j = degree >= n - 1 ? k : index_below(&edge_seed, n);
            if (j == i || (degree >= n - 1 && j < i)) continue;
            w = 0.6 + 0.5 * test_uniform(&weight_seed);
            add(&d, i, i, w);
            add(&d, j, j, w);
            add(&d, i, j, -w);
            add(&d, j, i, -w);
        }
    return d;
}

/* Nonsymmetric: the diagonal plus per_col random entries in each column, values uniform in
 * [-1, 1) (the diagonal diag + [-1, 1)). Pattern from pattern_seed, values from value_seed. */
static dense random_general(int n, int per_col, double diag, unsigned long long pattern_seed,
                            unsigned long long value_seed)
{
    dense d = dense_new(n);
    size_t p;
    int j, k;
    for (j = 0; j < n; j++) {
        d.mask[j + (size_t)j * n] = 1;
        for (k = 0; k < per_col; k++) d.mask[index_below(&pattern_seed, n) + (size_t)j * n] = 1;
    }
    for (p = 0; p < (size_t)n * n; p++)
        if (d.mask[p]) d.a[p] = test_uniform(&value_seed);
    for (j = 0; j < n; j++) d.a[j + (size_t)j * n] += diag;
    return d;
}

/* The compressed column form of the masked entries (all of them, or only row <= column). */
typedef struct csc {
    int n;
    int *colptr, *rowind;
    double *values;
} csc;

static csc to_csc(const dense *d, int upper)
{
    const int n = d->n;
    csc m;
    int i, j, nz = 0;
    m.n = n;
    m.colptr = malloc(((size_t)n + 1) * sizeof *m.colptr);
    m.rowind = malloc(((size_t)n * n + 1) * sizeof *m.rowind);
    m.values = malloc(((size_t)n * n + 1) * sizeof *m.values);
    ck_assert(m.colptr && m.rowind && m.values);
    for (j = 0; j < n; j++) {
        m.colptr[j] = nz;
        for (i = 0; i < (upper ? j + 1 : n); i++)
            if (d->mask[i + (size_t)j * n]) {
                m.rowind[nz] = i;
                m.values[nz++] = d->a[i + (size_t)j * n];
            }
    }
    m.colptr[n] = nz;
    return m;
}

static void csc_free(csc *m)
{
    free(m->colptr);
    free(m->rowind);
    free(m->values);
}

static double *random_vector(int n, unsigned long long seed)
{
    double *b = malloc((size_t)n * sizeof *b);
    int i;
    ck_assert_ptr_nonnull(b);
    for (i = 0; i < n; i++) b[i] = test_uniform(&seed);
    return b;
}

/* ||a x - b||_inf / (||a||_inf ||x||_inf) with the dense matrix. */
static double relative_residual(const dense *d, const double *x, const double *b)
{
    const int n = d->n;
    double rmax = 0.0, amax = 0.0, xmax = 0.0;
    int i, j;
    for (i = 0; i < n; i++) {
        double r = -b[i], row = 0.0;
        for (j = 0; j < n; j++) {
            r += d->a[i + (size_t)j * n] * x[j];
            row += fabs(d->a[i + (size_t)j * n]);
        }
        rmax = fmax(rmax, fabs(r));
        amax = fmax(amax, row);
        xmax = fmax(xmax, fabs(x[i]));
    }
    return rmax / (amax * xmax);
}

static fbf__sparse_chol *new_chol(void)
{
    fbf__sparse_chol *s = NULL;
    ck_assert_int_eq(fbf__sparse_chol_create(NULL, &s), FBF_OK);
    ck_assert_ptr_nonnull(s);
    return s;
}

static fbf__sparse_lu *new_lu(void)
{
    fbf__sparse_lu *s = NULL;
    ck_assert_int_eq(fbf__sparse_lu_create(NULL, &s), FBF_OK);
    ck_assert_ptr_nonnull(s);
    return s;
}

static fbf_status chol_factor(fbf__sparse_chol *s, const csc *m)
{
    return fbf__sparse_chol_factor(s, m->n, m->colptr, m->rowind, m->values);
}

static fbf_status lu_factor(fbf__sparse_lu *s, const csc *m)
{
    return fbf__sparse_lu_factor(s, m->n, m->colptr, m->rowind, m->values);
}

/* Solves with the current factor for a random b; returns the relative residual against d. */
static double chol_residual(fbf__sparse_chol *s, const dense *d, unsigned long long seed)
{
    double *b = random_vector(d->n, seed), *x = random_vector(d->n, seed), r;
    ck_assert_int_eq(fbf__sparse_chol_solve(s, x), FBF_OK);
    r = relative_residual(d, x, b);
    free(b);
    free(x);
    return r;
}

static double lu_residual(fbf__sparse_lu *s, const dense *d, unsigned long long seed)
{
    double *b = random_vector(d->n, seed), *x = random_vector(d->n, seed), r;
    ck_assert_int_eq(fbf__sparse_lu_solve(s, x), FBF_OK);
    r = relative_residual(d, x, b);
    free(b);
    free(x);
    return r;
}

/* The status of factoring the upper triangle of d with a fresh object. */
static fbf_status chol_status_of(const dense *d)
{
    fbf__sparse_chol *s = new_chol();
    csc m = to_csc(d, 1);
    fbf_status st = chol_factor(s, &m);
    csc_free(&m);
    fbf__sparse_chol_destroy(s);
    return st;
}

static fbf_status lu_status_of(const dense *d)
{
    fbf__sparse_lu *s = new_lu();
    csc m = to_csc(d, 0);
    fbf_status st = lu_factor(s, &m);
    csc_free(&m);
    fbf__sparse_lu_destroy(s);
    return st;
}

/* ---- CHOLMOD: solutions ---------------------------------------------------------------------- */

static const int sizes[] = {1, 5, 50, 500};

START_TEST(test_chol_random)
{
    const int n = sizes[_i];
    dense d = laplacian(n, 3, 100u + (unsigned)n, 200u + (unsigned)n, 1.0);
    csc m = to_csc(&d, 1);
    fbf__sparse_chol *s = new_chol();

    ck_assert_int_eq(chol_factor(s, &m), FBF_OK);
    ck_assert_double_le(chol_residual(s, &d, 300u + (unsigned)n), 1e-12);
    ck_assert_double_le(chol_residual(s, &d, 400u + (unsigned)n), 1e-12); /* factor kept */
    ck_assert_int_eq(fbf__sparse_chol_analyses(s), 1);
    fbf__sparse_chol_destroy(s);
    csc_free(&m);
    dense_free(&d);
}
END_TEST

/* Every entry present: one big supernode. */
START_TEST(test_chol_dense_pattern)
{
    const int n = 200;
    dense d = laplacian(n, n, 1u, 2u, 1.0);
    csc m = to_csc(&d, 1);
    fbf__sparse_chol *s = new_chol();

    ck_assert_int_eq(m.colptr[n], n * (n + 1) / 2);
    ck_assert_int_eq(chol_factor(s, &m), FBF_OK);
    ck_assert_double_le(chol_residual(s, &d, 3u), 1e-12);
    fbf__sparse_chol_destroy(s);
    csc_free(&m);
    dense_free(&d);
}
END_TEST

/* Same pattern, new values: the analysis is reused and the answer is the new matrix's. */
START_TEST(test_chol_refactor)
{
    const int n = 300;
    dense d1 = laplacian(n, 3, 11u, 12u, 1.0), d2 = laplacian(n, 3, 11u, 13u, 5.0);
    csc m1 = to_csc(&d1, 1), m2 = to_csc(&d2, 1);
    fbf__sparse_chol *s = new_chol();
    double *b = random_vector(n, 14u), *x = random_vector(n, 14u);
    int j, p;

    ck_assert_int_eq(m1.colptr[n], m2.colptr[n]);
    ck_assert(memcmp(m1.rowind, m2.rowind, (size_t)m1.colptr[n] * sizeof(int)) == 0);
    ck_assert_int_eq(chol_factor(s, &m1), FBF_OK);
    ck_assert_double_le(chol_residual(s, &d1, 15u), 1e-12);
    ck_assert_int_eq(chol_factor(s, &m2), FBF_OK);
    ck_assert_int_eq(fbf__sparse_chol_analyses(s), 1);
    ck_assert_int_eq(fbf__sparse_chol_solve(s, x), FBF_OK);
    ck_assert_double_le(relative_residual(&d2, x, b), 1e-12);
    ck_assert_double_gt(relative_residual(&d1, x, b), 1e-3); /* really the new values */

    /* an explicit zero in the pattern is still the same pattern */
    for (j = 1; m2.rowind[m2.colptr[j]] == j; j++) continue; /* a column with an off-diagonal */
    p = m2.colptr[j];
    m2.values[p] = 0.0;
    d2.a[m2.rowind[p] + (size_t)j * n] = d2.a[j + (size_t)m2.rowind[p] * n] = 0.0;
    ck_assert_int_eq(chol_factor(s, &m2), FBF_OK);
    ck_assert_int_eq(fbf__sparse_chol_analyses(s), 1);
    ck_assert_double_le(chol_residual(s, &d2, 16u), 1e-12);
    ck_assert_int_eq(chol_factor(s, &m1), FBF_OK);
    ck_assert_int_eq(fbf__sparse_chol_analyses(s), 1);
    ck_assert_double_le(chol_residual(s, &d1, 17u), 1e-12);

    fbf__sparse_chol_destroy(s);
    free(b);
    free(x);
    csc_free(&m1);
    csc_free(&m2);
    dense_free(&d1);
    dense_free(&d2);
}
END_TEST

/* A new pattern (same n or another n) is analysed anew. */
START_TEST(test_chol_new_pattern)
{
    dense a = laplacian(60, 3, 21u, 22u, 1.0), b = laplacian(60, 4, 23u, 24u, 1.0),
          c = laplacian(90, 3, 25u, 26u, 0.5);
    csc ma = to_csc(&a, 1), mb = to_csc(&b, 1), mc = to_csc(&c, 1);
    fbf__sparse_chol *s = new_chol();

    ck_assert_int_eq(chol_factor(s, &ma), FBF_OK);
    ck_assert_double_le(chol_residual(s, &a, 27u), 1e-12);
    ck_assert_int_eq(chol_factor(s, &mb), FBF_OK);
    ck_assert_int_eq(fbf__sparse_chol_analyses(s), 2);
    ck_assert_double_le(chol_residual(s, &b, 28u), 1e-12);
    ck_assert_int_eq(chol_factor(s, &mc), FBF_OK);
    ck_assert_int_eq(fbf__sparse_chol_analyses(s), 3);
    ck_assert_double_le(chol_residual(s, &c, 29u), 1e-12);
    ck_assert_int_eq(chol_factor(s, &mc), FBF_OK);
    ck_assert_int_eq(fbf__sparse_chol_analyses(s), 3);
    ck_assert_int_eq(chol_factor(s, &ma), FBF_OK);
    ck_assert_int_eq(fbf__sparse_chol_analyses(s), 4);
    ck_assert_double_le(chol_residual(s, &a, 30u), 1e-12);

    fbf__sparse_chol_destroy(s);
    csc_free(&ma);
    csc_free(&mb);
    csc_free(&mc);
    dense_free(&a);
    dense_free(&b);
    dense_free(&c);
}
END_TEST

/* ---- CHOLMOD: failures ----------------------------------------------------------------------- */

static dense two_by_two(double a00, double a01, double a11)
{
    dense d = dense_new(2);
    set(&d, 0, 0, a00);
    set(&d, 0, 1, a01);
    set(&d, 1, 0, a01);
    set(&d, 1, 1, a11);
    return d;
}

START_TEST(test_chol_not_posdef)
{
    dense d;
    d = two_by_two(1.0, 2.0, 1.0); /* indefinite */
    ck_assert_int_eq(chol_status_of(&d), FBF_E_SINGULAR);
    dense_free(&d);
    d = two_by_two(1.0, 1.0, 1.0); /* exactly singular */
    ck_assert_int_eq(chol_status_of(&d), FBF_E_SINGULAR);
    dense_free(&d);
    d = two_by_two(1.0, 1.0, 1.0 + DBL_EPSILON); /* pivot eps <= 2 eps max A_jj */
    ck_assert_int_eq(chol_status_of(&d), FBF_E_SINGULAR);
    dense_free(&d);
    d = two_by_two(1.0, 1.0, 1.0 + 1e-10); /* small but real */
    ck_assert_int_eq(chol_status_of(&d), FBF_OK);
    dense_free(&d);
    d = two_by_two(1e-300, 0.0, 1e-300); /* tiny but perfectly conditioned */
    ck_assert_int_eq(chol_status_of(&d), FBF_OK);
    dense_free(&d);
    d = two_by_two(1.0, 0.5, 0.0); /* zero diagonal entry */
    ck_assert_int_eq(chol_status_of(&d), FBF_E_SINGULAR);
    d.mask[3] = 0; /* and a missing one */
    ck_assert_int_eq(chol_status_of(&d), FBF_E_SINGULAR);
    dense_free(&d);
    d = dense_new(1);
    set(&d, 0, 0, -1.0);
    ck_assert_int_eq(chol_status_of(&d), FBF_E_SINGULAR);
    dense_free(&d);
    d = laplacian(50, 3, 31u, 32u, 0.0); /* positive semidefinite only */
    ck_assert_int_eq(chol_status_of(&d), FBF_E_SINGULAR);
    dense_free(&d);
    d = laplacian(200, 3, 33u, 34u, -0.5); /* indefinite */
    ck_assert_int_eq(chol_status_of(&d), FBF_E_SINGULAR);
    dense_free(&d);
}
END_TEST

/* After FBF_E_SINGULAR the object has no factor, and refactors fine with good values. */
START_TEST(test_chol_recovers_after_failure)
{
    const int n = 80;
    dense good = laplacian(n, 3, 41u, 42u, 1.0), bad = laplacian(n, 3, 41u, 42u, -3.0);
    csc mg = to_csc(&good, 1), mbad = to_csc(&bad, 1);
    fbf__sparse_chol *s = new_chol();
    double *x = random_vector(n, 43u);

    ck_assert_int_eq(fbf__sparse_chol_solve(s, x), FBF_E_INVALID_ARGUMENT); /* nothing yet */
    ck_assert_int_eq(chol_factor(s, &mg), FBF_OK);
    ck_assert_int_eq(chol_factor(s, &mbad), FBF_E_SINGULAR);
    ck_assert_int_eq(fbf__sparse_chol_solve(s, x), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(chol_factor(s, &mg), FBF_OK);
    ck_assert_int_eq(fbf__sparse_chol_analyses(s), 1);
    ck_assert_double_le(chol_residual(s, &good, 44u), 1e-12);
    fbf__sparse_chol_destroy(s);
    free(x);
    csc_free(&mg);
    csc_free(&mbad);
    dense_free(&good);
    dense_free(&bad);
}
END_TEST

START_TEST(test_chol_not_finite)
{
    const int n = 40;
    dense d = laplacian(n, 3, 51u, 52u, 1.0);
    csc m = to_csc(&d, 1);
    fbf__sparse_chol *s = new_chol();
    const double keep = m.values[7];
    double *x;

    ck_assert_int_eq(chol_factor(s, &m), FBF_OK);
    m.values[7] = NAN;
    ck_assert_int_eq(chol_factor(s, &m), FBF_E_NOT_FINITE);
    m.values[7] = INFINITY;
    ck_assert_int_eq(chol_factor(s, &m), FBF_E_NOT_FINITE);
    m.values[7] = -INFINITY;
    ck_assert_int_eq(chol_factor(s, &m), FBF_E_NOT_FINITE);
    m.values[7] = keep;
    ck_assert_double_le(chol_residual(s, &d, 53u), 1e-12); /* the refused calls changed nothing */

    x = random_vector(n, 54u);
    x[5] = NAN;
    ck_assert_int_eq(fbf__sparse_chol_solve(s, x), FBF_E_NOT_FINITE);
    ck_assert(isnan(x[5])); /* b untouched */
    free(x);
    fbf__sparse_chol_destroy(s);
    csc_free(&m);
    dense_free(&d);
}
END_TEST

/* The bad-CSC cases shared by both kernels, on the 3-by-3 upper pattern
 *   column 0: row 0; column 1: rows 0, 1; column 2: rows 1, 2. */
typedef fbf_status (*factor_fn)(void *s, int n, const int *colptr, const int *rowind,
                                const double *values);

static fbf_status chol_factor_fn(void *s, int n, const int *cp, const int *ri, const double *v)
{
    return fbf__sparse_chol_factor(s, n, cp, ri, v);
}

static fbf_status lu_factor_fn(void *s, int n, const int *cp, const int *ri, const double *v)
{
    return fbf__sparse_lu_factor(s, n, cp, ri, v);
}

static void check_bad_csc(void *s, factor_fn factor)
{
    int cp[4] = {0, 1, 3, 5}, ri[5] = {0, 0, 1, 1, 2};
    const double v[5] = {4.0, -1.0, 4.0, -1.0, 4.0};

    ck_assert_int_eq(factor(NULL, 3, cp, ri, v), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(factor(s, 0, cp, ri, v), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(factor(s, -1, cp, ri, v), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(factor(s, 3, NULL, ri, v), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(factor(s, 3, cp, NULL, v), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(factor(s, 3, cp, ri, NULL), FBF_E_INVALID_ARGUMENT);
    cp[0] = 1; /* colptr[0] != 0 */
    ck_assert_int_eq(factor(s, 3, cp, ri, v), FBF_E_INVALID_ARGUMENT);
    cp[0] = 0;
    cp[2] = 0; /* decreasing */
    ck_assert_int_eq(factor(s, 3, cp, ri, v), FBF_E_INVALID_ARGUMENT);
    cp[2] = 3;
    ri[3] = -1;
    ck_assert_int_eq(factor(s, 3, cp, ri, v), FBF_E_INVALID_ARGUMENT);
    ri[3] = 3; /* = n */
    ck_assert_int_eq(factor(s, 3, cp, ri, v), FBF_E_INVALID_ARGUMENT);
    ri[3] = 2, ri[4] = 1; /* unsorted column */
    ck_assert_int_eq(factor(s, 3, cp, ri, v), FBF_E_INVALID_ARGUMENT);
    ri[3] = 2, ri[4] = 2; /* duplicate */
    ck_assert_int_eq(factor(s, 3, cp, ri, v), FBF_E_INVALID_ARGUMENT);
    ri[3] = 1, ri[4] = 2;
    ck_assert_int_eq(factor(s, 3, cp, ri, v), FBF_OK);
}

START_TEST(test_chol_invalid_arguments)
{
    fbf__sparse_chol *s = new_chol();
    int cp[3] = {0, 2, 3}, ri[3] = {0, 1, 1};
    const double v[3] = {2.0, -1.0, 2.0};
    double b[3] = {1.0, 2.0, 3.0};

    ck_assert_int_eq(fbf__sparse_chol_create(NULL, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__sparse_chol_solve(s, b), FBF_E_INVALID_ARGUMENT); /* not factored */
    check_bad_csc(s, chol_factor_fn);
    /* a lower-triangle entry (row 1 of column 0) is refused */
    ck_assert_int_eq(fbf__sparse_chol_factor(s, 2, cp, ri, v), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__sparse_chol_solve(NULL, b), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__sparse_chol_solve(s, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__sparse_chol_solve(s, b), FBF_OK); /* the 3-by-3 of check_bad_csc */
    ck_assert_double_eq_tol(4.0 * b[0] - b[1], 1.0, 1e-14);
    ck_assert_double_eq_tol(-b[0] + 4.0 * b[1] - b[2], 2.0, 1e-14);
    ck_assert_double_eq_tol(-b[1] + 4.0 * b[2], 3.0, 1e-14);
    ck_assert_int_eq(fbf__sparse_chol_analyses(NULL), 0);
    fbf__sparse_chol_destroy(s);
    fbf__sparse_chol_destroy(NULL);
}
END_TEST

/* ---- allocation failures ------------------------------------------------------------------- */

/* A new object (KLU or CHOLMOD) factoring m (of d), then me (of e, another pattern). */
typedef struct sparse_case {
    int lu;
    const dense *d, *e;
    const csc *m, *me;
    unsigned long long seed;
} sparse_case;

static double sparse_residual(const sparse_case *c, void *s, const dense *d, unsigned long long k)
{
    return c->lu ? lu_residual(s, d, c->seed + k) : chol_residual(s, d, c->seed + k);
}

/* A failed create leaves no object; with 3 blocks (object, column pointers, row indices) each
 * factor solves; a failed re-analysis for me keeps m's, which refactors without a new one. */
static fbf_status sparse_alloc_case(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    const sparse_case *c = ctx;
    const factor_fn factor = c->lu ? lu_factor_fn : chol_factor_fn;
    fbf__sparse_chol *chol = (fbf__sparse_chol *)state; /* must become NULL */
    fbf__sparse_lu *lu = (fbf__sparse_lu *)state;
    fbf_status st = c->lu ? fbf__sparse_lu_create(a, &lu) : fbf__sparse_chol_create(a, &chol);
    void *s = c->lu ? (void *)lu : (void *)chol;
    int analyses;
    if (st != FBF_OK) {
        ck_assert_ptr_null(s);
        return st;
    }
    st = factor(s, c->m->n, c->m->colptr, c->m->rowind, c->m->values);
    if (st == FBF_OK) {
        ck_assert_int_eq(state->live, 3);
        ck_assert_double_le(sparse_residual(c, s, c->d, 0), 1e-12);
        st = factor(s, c->me->n, c->me->colptr, c->me->rowind, c->me->values);
        ck_assert_int_eq(state->live, 3);
        if (st == FBF_OK) {
            ck_assert_double_le(sparse_residual(c, s, c->e, 1), 1e-12);
        } else {
            ck_assert_int_eq(factor(s, c->m->n, c->m->colptr, c->m->rowind, c->m->values), FBF_OK);
            analyses = c->lu ? fbf__sparse_lu_analyses(lu) : fbf__sparse_chol_analyses(chol);
            ck_assert_int_eq(analyses, 1);
            ck_assert_double_le(sparse_residual(c, s, c->d, 2), 1e-12);
        }
    }
    if (c->lu) fbf__sparse_lu_destroy(lu);
    else fbf__sparse_chol_destroy(chol);
    return st;
}

/* Every allocation of the wrapper (object, pattern copies) failing in turn: FBF_E_NOMEM, no
 * leak; a failed re-analysis keeps the old one. */
START_TEST(test_chol_alloc_failure)
{
    const int n = 30;
    dense d = laplacian(n, 3, 61u, 62u, 1.0), e = laplacian(n, 4, 63u, 64u, 1.0);
    csc m = to_csc(&d, 1), me = to_csc(&e, 1);
    sparse_case c = {0, &d, &e, &m, &me, 65u};
    /* object, then column pointers and row indices of each pattern */
    ck_assert_int_ge(for_each_failing_allocation(sparse_alloc_case, &c, 100), 5);
    csc_free(&m);
    csc_free(&me);
    dense_free(&d);
    dense_free(&e);
}
END_TEST

/* ---- KLU ------------------------------------------------------------------------------------- */

START_TEST(test_lu_random)
{
    const int n = sizes[_i];
    dense d = random_general(n, 4, 0.0, 500u + (unsigned)n, 600u + (unsigned)n);
    csc m = to_csc(&d, 0);
    fbf__sparse_lu *s = new_lu();

    ck_assert_int_eq(lu_factor(s, &m), FBF_OK);
    ck_assert_double_le(lu_residual(s, &d, 700u + (unsigned)n), 1e-12);
    ck_assert_double_le(lu_residual(s, &d, 800u + (unsigned)n), 1e-12);
    ck_assert_int_eq(fbf__sparse_lu_analyses(s), 1);
    ck_assert_int_eq(fbf__sparse_lu_full_factors(s), 1);
    fbf__sparse_lu_destroy(s);
    csc_free(&m);
    dense_free(&d);
}
END_TEST

/* The project's system: [K -s; s^T 0] with K = diag(K_x, K_y, K_z), each a Laplacian plus a
 * positive diagonal, some "fixed" diagonals set to the penalty 1e9 (or not), s > 0. */
static dense saddle(int N, double penalty, unsigned long long seed)
{
    const int n = 3 * N + 1;
    dense d = dense_new(n);
    int b, i, j;
    for (b = 0; b < 3; b++) {
        dense k = laplacian(N, 3, seed + (unsigned)b, seed + 10u + (unsigned)b, 0.2);
        for (j = 0; j < N; j++)
            for (i = 0; i < N; i++)
                if (k.mask[i + (size_t)j * N]) set(&d, i + b * N, j + b * N, k.a[i + (size_t)j * N]);
        if (penalty > 0.0)
            for (i = 0; i < N; i += 7) set(&d, i + b * N, i + b * N, penalty);
        dense_free(&k);
    }
    for (i = 0; i < 3 * N; i++) {
        const double si = 1.0 + 0.5 * test_uniform(&seed);
        set(&d, i, n - 1, -si);
        set(&d, n - 1, i, si);
    }
    return d;
}

START_TEST(test_lu_saddle_point)
{
    static const double penalties[] = {0.0, 1e9};
    size_t k;
    for (k = 0; k < 2; k++) {
        dense d = saddle(70, penalties[k], 71u + k);
        csc m = to_csc(&d, 0);
        fbf__sparse_lu *s = new_lu();
        ck_assert(!d.mask[(size_t)d.n * d.n - 1]); /* no (n-1, n-1) entry */
        ck_assert_int_eq(lu_factor(s, &m), FBF_OK);
        ck_assert_double_le(lu_residual(s, &d, 72u + k), 1e-12);
        fbf__sparse_lu_destroy(s);
        csc_free(&m);
        dense_free(&d);
    }
}
END_TEST

/* Same pattern: klu_refactor, no new analysis and no new pivoting; the new values' answer. */
START_TEST(test_lu_refactor)
{
    const int n = 200;
    dense d1 = random_general(n, 4, 3.0, 81u, 82u), d2 = random_general(n, 4, 3.0, 81u, 83u);
    csc m1 = to_csc(&d1, 0), m2 = to_csc(&d2, 0);
    fbf__sparse_lu *s = new_lu();
    double *b = random_vector(n, 84u), *x = random_vector(n, 84u);

    ck_assert_int_eq(lu_factor(s, &m1), FBF_OK);
    ck_assert_double_le(lu_residual(s, &d1, 85u), 1e-12);
    ck_assert_int_eq(lu_factor(s, &m2), FBF_OK);
    ck_assert_int_eq(fbf__sparse_lu_analyses(s), 1);
    ck_assert_int_eq(fbf__sparse_lu_full_factors(s), 1);
    ck_assert_int_eq(fbf__sparse_lu_solve(s, x), FBF_OK);
    ck_assert_double_le(relative_residual(&d2, x, b), 1e-12);
    ck_assert_double_gt(relative_residual(&d1, x, b), 1e-3);
    ck_assert_int_eq(lu_factor(s, &m1), FBF_OK);
    ck_assert_int_eq(fbf__sparse_lu_full_factors(s), 1);
    ck_assert_double_le(lu_residual(s, &d1, 86u), 1e-12);

    fbf__sparse_lu_destroy(s);
    free(b);
    free(x);
    csc_free(&m1);
    csc_free(&m2);
    dense_free(&d1);
    dense_free(&d2);
}
END_TEST

/* The old pivots do not fit the new values: klu_factor again (same analysis). */
START_TEST(test_lu_refactor_fallback)
{
    dense a = two_by_two(2.0, 1.0, 2.0), z = two_by_two(0.0, 1.0, 0.0), o = two_by_two(1.0, 1.0, 1.0);
    csc ma = to_csc(&a, 0), mz = to_csc(&z, 0), mo = to_csc(&o, 0);
    fbf__sparse_lu *s = new_lu();
    double x[2] = {1.0, 2.0};

    ck_assert_int_eq(lu_factor(s, &ma), FBF_OK);
    ck_assert_int_eq(fbf__sparse_lu_full_factors(s), 1);
    ck_assert_int_eq(lu_factor(s, &mz), FBF_OK); /* zero diagonal: the old pivots fail */
    ck_assert_int_eq(fbf__sparse_lu_full_factors(s), 2);
    ck_assert_int_eq(fbf__sparse_lu_solve(s, x), FBF_OK);
    ck_assert_double_eq_tol(x[0], 2.0, 1e-15);
    ck_assert_double_eq_tol(x[1], 1.0, 1e-15);
    ck_assert_int_eq(lu_factor(s, &mo), FBF_E_SINGULAR);
    ck_assert_int_eq(fbf__sparse_lu_solve(s, x), FBF_E_INVALID_ARGUMENT); /* no factor */
    ck_assert_int_eq(lu_factor(s, &ma), FBF_OK);
    ck_assert_int_eq(fbf__sparse_lu_analyses(s), 1);
    ck_assert_double_le(lu_residual(s, &a, 87u), 1e-14);

    fbf__sparse_lu_destroy(s);
    csc_free(&ma);
    csc_free(&mz);
    csc_free(&mo);
    dense_free(&a);
    dense_free(&z);
    dense_free(&o);
}
END_TEST

START_TEST(test_lu_new_pattern)
{
    dense a = random_general(50, 3, 0.0, 91u, 92u), b = random_general(50, 3, 0.0, 93u, 94u),
          c = random_general(77, 5, 0.0, 95u, 96u);
    csc ma = to_csc(&a, 0), mb = to_csc(&b, 0), mc = to_csc(&c, 0);
    fbf__sparse_lu *s = new_lu();

    ck_assert_int_eq(lu_factor(s, &ma), FBF_OK);
    ck_assert_int_eq(lu_factor(s, &mb), FBF_OK);
    ck_assert_int_eq(fbf__sparse_lu_analyses(s), 2);
    ck_assert_double_le(lu_residual(s, &b, 97u), 1e-12);
    ck_assert_int_eq(lu_factor(s, &mc), FBF_OK);
    ck_assert_int_eq(fbf__sparse_lu_analyses(s), 3);
    ck_assert_double_le(lu_residual(s, &c, 98u), 1e-12);
    fbf__sparse_lu_destroy(s);
    csc_free(&ma);
    csc_free(&mb);
    csc_free(&mc);
    dense_free(&a);
    dense_free(&b);
    dense_free(&c);
}
END_TEST

START_TEST(test_lu_singular)
{
    static const int ns[] = {1, 10, 100};
    size_t k;
    dense d;
    int i;

    for (k = 0; k < sizeof ns / sizeof ns[0]; k++) {
        const int n = ns[k];
        d = random_general(n, 4, 0.0, 101u + k, 102u + k); /* an empty column */
        for (i = 0; i < n; i++) d.mask[i + (size_t)(n / 2) * n] = 0;
        ck_assert_int_eq(lu_status_of(&d), FBF_E_SINGULAR);
        dense_free(&d);
        d = random_general(n, 4, 0.0, 103u + k, 104u + k); /* a column of explicit zeros */
        for (i = 0; i < n; i++) d.a[i + (size_t)(n - 1) * n] = 0.0;
        ck_assert_int_eq(lu_status_of(&d), FBF_E_SINGULAR);
        dense_free(&d);
    }
    d = random_general(30, 4, 0.0, 105u, 106u); /* two equal rows */
    for (i = 0; i < 30; i++) {
        d.mask[20 + (size_t)i * 30] = d.mask[3 + (size_t)i * 30];
        d.a[20 + (size_t)i * 30] = d.a[3 + (size_t)i * 30];
    }
    ck_assert_int_eq(lu_status_of(&d), FBF_E_SINGULAR);
    dense_free(&d);
    d = random_general(60, 4, 0.0, 107u, 108u); /* a column the sum of two others */
    for (i = 0; i < 60; i++) {
        d.mask[i + (size_t)7 * 60] |= d.mask[i + (size_t)8 * 60] | d.mask[i + (size_t)9 * 60];
        d.a[i + (size_t)7 * 60] = d.a[i + (size_t)8 * 60] + d.a[i + (size_t)9 * 60];
    }
    ck_assert_int_eq(lu_status_of(&d), FBF_E_SINGULAR);
    dense_free(&d);
    d = two_by_two(1.0, 1.0, 1.0 + DBL_EPSILON);
    ck_assert_int_eq(lu_status_of(&d), FBF_E_SINGULAR);
    dense_free(&d);
    d = two_by_two(1.0, 1.0, 1.0 + 1e-10);
    ck_assert_int_eq(lu_status_of(&d), FBF_OK);
    dense_free(&d);
    d = two_by_two(1e-200, 0.0, 1e100); /* badly scaled rows, perfectly conditioned after scaling */
    ck_assert_int_eq(lu_status_of(&d), FBF_OK);
    dense_free(&d);
}
END_TEST

START_TEST(test_lu_not_finite)
{
    const int n = 40;
    dense d = random_general(n, 4, 0.0, 111u, 112u);
    csc m = to_csc(&d, 0);
    fbf__sparse_lu *s = new_lu();
    const double keep = m.values[9];
    double *x;

    ck_assert_int_eq(lu_factor(s, &m), FBF_OK);
    m.values[9] = NAN;
    ck_assert_int_eq(lu_factor(s, &m), FBF_E_NOT_FINITE);
    m.values[9] = INFINITY;
    ck_assert_int_eq(lu_factor(s, &m), FBF_E_NOT_FINITE);
    m.values[9] = keep;
    ck_assert_double_le(lu_residual(s, &d, 113u), 1e-12);
    x = random_vector(n, 114u);
    x[0] = -INFINITY;
    ck_assert_int_eq(fbf__sparse_lu_solve(s, x), FBF_E_NOT_FINITE);
    ck_assert(isinf(x[0]));
    free(x);
    fbf__sparse_lu_destroy(s);
    csc_free(&m);
    dense_free(&d);
}
END_TEST

START_TEST(test_lu_invalid_arguments)
{
    fbf__sparse_lu *s = new_lu();
    double b[3] = {1.0, 2.0, 3.0};

    ck_assert_int_eq(fbf__sparse_lu_create(NULL, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__sparse_lu_solve(s, b), FBF_E_INVALID_ARGUMENT);
    check_bad_csc(s, lu_factor_fn); /* ends with the upper triangle as a general matrix */
    ck_assert_int_eq(fbf__sparse_lu_solve(NULL, b), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__sparse_lu_solve(s, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__sparse_lu_solve(s, b), FBF_OK);
    ck_assert_double_eq_tol(4.0 * b[0] - b[1], 1.0, 1e-14);
    ck_assert_double_eq_tol(4.0 * b[1] - b[2], 2.0, 1e-14);
    ck_assert_double_eq_tol(4.0 * b[2], 3.0, 1e-14);
    ck_assert_int_eq(fbf__sparse_lu_analyses(NULL), 0);
    ck_assert_int_eq(fbf__sparse_lu_full_factors(NULL), 0);
    fbf__sparse_lu_destroy(s);
    fbf__sparse_lu_destroy(NULL);
}
END_TEST

START_TEST(test_lu_alloc_failure)
{
    const int n = 30;
    dense d = random_general(n, 4, 0.0, 121u, 122u), e = random_general(n, 5, 0.0, 124u, 125u);
    csc m = to_csc(&d, 0), me = to_csc(&e, 0);
    sparse_case c = {1, &d, &e, &m, &me, 123u};
    ck_assert_int_ge(for_each_failing_allocation(sparse_alloc_case, &c, 100), 5);
    csc_free(&m);
    csc_free(&me);
    dense_free(&d);
    dense_free(&e);
}
END_TEST

Suite *sparse_suite(void)
{
    Suite *s = suite_create("sparse");
    TCase *chol = tcase_create("cholmod");
    TCase *lu = tcase_create("klu");

    tcase_set_timeout(chol, 60);
    tcase_add_loop_test(chol, test_chol_random, 0, (int)(sizeof sizes / sizeof sizes[0]));
    tcase_add_test(chol, test_chol_dense_pattern);
    tcase_add_test(chol, test_chol_refactor);
    tcase_add_test(chol, test_chol_new_pattern);
    tcase_add_test(chol, test_chol_not_posdef);
    tcase_add_test(chol, test_chol_recovers_after_failure);
    tcase_add_test(chol, test_chol_not_finite);
    tcase_add_test(chol, test_chol_invalid_arguments);
    tcase_add_test(chol, test_chol_alloc_failure);
    suite_add_tcase(s, chol);

    tcase_set_timeout(lu, 60);
    tcase_add_loop_test(lu, test_lu_random, 0, (int)(sizeof sizes / sizeof sizes[0]));
    tcase_add_test(lu, test_lu_saddle_point);
    tcase_add_test(lu, test_lu_refactor);
    tcase_add_test(lu, test_lu_refactor_fallback);
    tcase_add_test(lu, test_lu_new_pattern);
    tcase_add_test(lu, test_lu_singular);
    tcase_add_test(lu, test_lu_not_finite);
    tcase_add_test(lu, test_lu_invalid_arguments);
    tcase_add_test(lu, test_lu_alloc_failure);
    suite_add_tcase(s, lu);
    return s;
}

#else /* !FBF_HAVE_SUITESPARSE */

START_TEST(test_unsupported)
{
    fbf__sparse_chol *c = (fbf__sparse_chol *)&c;
    fbf__sparse_lu *l = (fbf__sparse_lu *)&l;
    static const int cp[2] = {0, 1}, ri[1] = {0};
    static const double v[1] = {1.0};
    double b[1] = {1.0};

    ck_assert_int_eq(fbf__sparse_chol_create(NULL, &c), FBF_E_UNSUPPORTED);
    ck_assert_ptr_null(c);
    ck_assert_int_eq(fbf__sparse_lu_create(NULL, &l), FBF_E_UNSUPPORTED);
    ck_assert_ptr_null(l);
    ck_assert_int_eq(fbf__sparse_chol_factor(NULL, 1, cp, ri, v), FBF_E_UNSUPPORTED);
    ck_assert_int_eq(fbf__sparse_chol_solve(NULL, b), FBF_E_UNSUPPORTED);
    ck_assert_int_eq(fbf__sparse_lu_factor(NULL, 1, cp, ri, v), FBF_E_UNSUPPORTED);
    ck_assert_int_eq(fbf__sparse_lu_solve(NULL, b), FBF_E_UNSUPPORTED);
    ck_assert_int_eq(fbf__sparse_chol_analyses(NULL), 0);
    ck_assert_int_eq(fbf__sparse_lu_analyses(NULL), 0);
    fbf__sparse_chol_destroy(NULL);
    fbf__sparse_lu_destroy(NULL);
    test_skip("the CHOLMOD and KLU wrapper tests");
}
END_TEST

Suite *sparse_suite(void)
{
    Suite *s = suite_create("sparse");
    TCase *tc = tcase_create("unsupported");
    tcase_add_test(tc, test_unsupported);
    suite_add_tcase(s, tc);
    return s;
}

#endif /* FBF_HAVE_SUITESPARSE */
