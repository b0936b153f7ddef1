/*
 * The kernel sections of fbf-bench: fiberfluid's dense kernels against LAPACK on the same
 * matrices, one row of the kernel table per operation and size. Each size runs fiberfluid,
 * OpenBLAS with one thread (the reference of the ratio) and OpenBLAS with its default thread
 * count in turn, `repeats` times; the table gets the medians and how far the answers are apart.
 * Inputs are copied fresh before every repeat, outside the timed region. To add a section, write
 * a `static int bench_xxx(bench_table *, const bench_options *)` and list it in `sections` at the
 * end.
 */
#include "bench.h"

#include "fiberfluid/paper.h"
#include "cholesky.h" /* private fbf__ kernels (the static library exports them) */

#include <lapacke.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * What the sections share: random problems, copies, the comparison, the buffers of one size.
 */

/* Deterministic uniform numbers in [-1, 1) (xorshift64). */
static double uniform(unsigned long long *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return (double)(*s >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/* The same matrix for LAPACK: the row-major a is A^T in column-major order, so dgetrf factors
 * A^T and dgetrs with 'T' solves A x = b (a symmetric A is itself); no transposition is timed on
 * either side. */
static void to_lapack(int n, double *const *a, double *at)
{
    const size_t row = (size_t)n * sizeof *at;
    int i;
    for (i = 1; i <= n; i++) memcpy(at + (size_t)(i - 1) * (size_t)n, a[i] + 1, row);
}

static void copy_matrix(int n, double *const *src, double *const *dst)
{
    int i;
    for (i = 1; i <= n; i++) memcpy(dst[i] + 1, src[i] + 1, (size_t)n * sizeof(double));
}

/* max |x1[i+1] - x0[i]| / max |x0[i]|, i < n. */
static double max_rel_diff(int n, const double *x1, const double *x0)
{
    double dmax = 0.0, xmax = 0.0;
    int i;
    for (i = 0; i < n; i++) {
        dmax = fmax(dmax, fabs(x1[i + 1] - x0[i]));
        xmax = fmax(xmax, fabs(x0[i]));
    }
    return xmax > 0.0 ? dmax / xmax : dmax;
}

/* The buffers of one size: which of them a section needs. */
typedef struct kernel_shape {
    int rhs;    /* vectors in b, x and xl */
    int single; /* 1: also x1 and xl1, one vector each */
    int pivots; /* 1: also indx and ipiv */
    int series; /* timed series, each of `repeats` doubles (at most MAX_SERIES) */
} kernel_shape;

enum { MAX_SERIES = 9 }; /* cholesky's: 3 who x 3 operations */

/* The buffers of one size, zeroed; those the shape does not ask for are NULL. b and x hold rhs
 * vectors of n + 1 doubles (1-based), xl the same room for LAPACK's (0-based, n apart). */
typedef struct kernel_data {
    double **a0, **a;         /* the problem and fiberfluid's copy (1-based) */
    double *at0, *at;         /* the same for LAPACK (column-major, n x n) */
    double *b, *x, *xl;       /* right-hand sides, fiberfluid's solutions, LAPACK's */
    double *x1, *xl1;         /* the single solve (cholesky) */
    int *indx;                /* fiberfluid's pivots (lu) */
    lapack_int *ipiv;         /* LAPACK's pivots (lu) */
    double *time[MAX_SERIES]; /* time[s][r]: series s, repeat r */
} kernel_data;

/* calloc(count, size), NULL for count 0; clears *ok when it fails. */
static void *zeroed(size_t count, size_t size, int *ok)
{
    void *p = count ? calloc(count, size) : NULL;
    if (count && !p) *ok = 0;
    return p;
}

static void kernel_data_free(kernel_data *d)
{
    int s;
    fbf_matrix_free(d->a0, NULL);
    fbf_matrix_free(d->a, NULL);
    free(d->at0);
    free(d->at);
    free(d->b);
    free(d->x);
    free(d->xl);
    free(d->x1);
    free(d->xl1);
    free(d->indx);
    free(d->ipiv);
    for (s = 0; s < MAX_SERIES; s++) free(d->time[s]);
}

/* Allocates the buffers of size n; -1 when one failed (kernel_data_free releases the rest). */
static int kernel_data_alloc(kernel_data *d, int n, const kernel_shape *k, int repeats)
{
    const size_t m = (size_t)n + 1, nn = (size_t)n * (size_t)n, v = (size_t)k->rhs * m;
    const size_t one = k->single ? m : 0, piv = k->pivots ? m : 0;
    int s, ok;
    memset(d, 0, sizeof *d);
    d->a0 = fbf_matrix_alloc(n, NULL);
    d->a = fbf_matrix_alloc(n, NULL);
    ok = d->a0 && d->a && k->series <= MAX_SERIES;
    d->at0 = zeroed(nn, sizeof *d->at0, &ok);
    d->at = zeroed(nn, sizeof *d->at, &ok);
    d->b = zeroed(v, sizeof *d->b, &ok);
    d->x = zeroed(v, sizeof *d->x, &ok);
    d->xl = zeroed(v, sizeof *d->xl, &ok);
    d->x1 = zeroed(one, sizeof *d->x1, &ok);
    d->xl1 = zeroed(one, sizeof *d->xl1, &ok);
    d->indx = zeroed(piv, sizeof *d->indx, &ok);
    d->ipiv = zeroed(piv, sizeof *d->ipiv, &ok);
    for (s = 0; s < k->series && s < MAX_SERIES; s++)
        d->time[s] = zeroed((size_t)repeats, sizeof *d->time[s], &ok);
    return ok ? 0 : -1;
}

/* ---------------------------------------------------------------------------------------------
 * Section "lu": fbf_lu_decompose / fbf_lu_backsubstitute against LAPACKE_dgetrf / dgetrs.
 */

/* Random diagonally dominant a[1..n][1..n] (fbf_matrix_alloc: contiguous rows of n+1) and b. */
static void lu_problem(int n, double **a, double *b)
{
    unsigned long long s = 0x9E3779B97F4A7C15ull ^ (unsigned long long)n;
    int i, j;
    for (i = 1; i <= n; i++) {
        for (j = 1; j <= n; j++) a[i][j] = uniform(&s);
        a[i][i] += (double)n;
        b[i] = uniform(&s);
    }
}

/* One timed LAPACK factor + solve; x[0..n-1] receives the solution. */
static int lapack_run(int n, const double *at0, double *at, lapack_int *ipiv, const double *b,
                      double *x, double *tf, double *ts)
{
    double t;
    lapack_int info;
    memcpy(at, at0, (size_t)n * (size_t)n * sizeof *at);
    memcpy(x, b + 1, (size_t)n * sizeof *x);
    t = now();
    info = LAPACKE_dgetrf(LAPACK_COL_MAJOR, n, n, at, n, ipiv);
    *tf = now() - t;
    if (info != 0) return -1;
    t = now();
    info = LAPACKE_dgetrs(LAPACK_COL_MAJOR, 'T', n, 1, at, n, ipiv, x, n);
    *ts = now() - t;
    return info == 0 ? 0 : -1;
}

/* One timed fiberfluid factor + solve; x[1..n] receives the solution. */
static int fbf_run(int n, double *const *a0, double **a, int *indx, const double *b, double *x,
                   double *tf, double *ts)
{
    double t, d;
    fbf_status s;
    copy_matrix(n, a0, a);
    memcpy(x + 1, b + 1, (size_t)n * sizeof *x);
    t = now();
    s = fbf_lu_decompose(a, n, indx, &d);
    *tf = now() - t;
    if (s != FBF_OK) return -1;
    t = now();
    s = fbf_lu_backsubstitute(a, n, indx, x);
    *ts = now() - t;
    return s == FBF_OK ? 0 : -1;
}

/* The timed series: factor and solve of fiberfluid, OpenBLAS 1 thread, default threads. */
enum { FBF_F, FBF_S, BLAS1_F, BLAS1_S, BLASN_F, BLASN_S, SERIES };

/* Runs fiberfluid, OpenBLAS with 1 thread and OpenBLAS with its default threads in turn,
 * `repeats` times, and adds the medians to the table. */
static int lu_size(bench_table *t, const bench_options *o, int n)
{
    static const kernel_shape shape = {1, 0, 1, SERIES};
    const int reps = o->repeats;
    const double dn = (double)n;
    kernel_data d;
    double diff = 0.0;
    double **tm = d.time;
    int r, ok;

    ok = kernel_data_alloc(&d, n, &shape, reps) == 0;
    if (ok) {
        lu_problem(n, d.a0, d.b);
        to_lapack(n, d.a0, d.at0);
    }
    for (r = 0; r < reps && ok; r++) {
        ok = fbf_run(n, d.a0, d.a, d.indx, d.b, d.x, &tm[FBF_F][r], &tm[FBF_S][r]) == 0;
        openblas_set_num_threads(1);
        ok = ok && lapack_run(n, d.at0, d.at, d.ipiv, d.b, d.xl, &tm[BLAS1_F][r],
                              &tm[BLAS1_S][r]) == 0;
        openblas_set_num_threads(o->blas_threads);
        ok = ok && lapack_run(n, d.at0, d.at, d.ipiv, d.b, d.xl, &tm[BLASN_F][r],
                              &tm[BLASN_S][r]) == 0;
        if (ok) diff = fmax(diff, max_rel_diff(n, d.x, d.xl));
    }
    if (!ok) {
        fprintf(stderr, "lu: n = %d failed (allocation or factorization)\n", n);
    } else if (!(diff <= 1e-9)) {
        fprintf(stderr, "lu: n = %d: fiberfluid and LAPACK solutions differ by %.3g\n", n, diff);
        ok = 0;
    } else {
        table_add(t, "lu", "decompose", n, 2.0 / 3.0 * dn * dn * dn, median(tm[FBF_F], reps),
                  median(tm[BLAS1_F], reps), median(tm[BLASN_F], reps), diff);
        table_add(t, "lu", "backsubstitute", n, 2.0 * dn * dn, median(tm[FBF_S], reps),
                  median(tm[BLAS1_S], reps), median(tm[BLASN_S], reps), diff);
    }
    kernel_data_free(&d);
    return ok ? 0 : -1;
}

static int bench_lu(bench_table *t, const bench_options *o)
{
    static const int sizes[] = {3 * 162 + 1, 3 * 642 + 1}; /* icospheres 2 and 3 */
    int i, count = o->quick ? 1 : 2, rc = 0;
    for (i = 0; i < count; i++) rc |= lu_size(t, o, sizes[i]);
    return rc;
}

/* ---------------------------------------------------------------------------------------------
 * Section "cholesky": fbf__cholesky_decompose / fbf__cholesky_solve (and _solve_many for the six
 * right-hand sides of a step, K^-1 S_d and K^-1 B_d for d = x, y, z) against LAPACKE_dpotrf /
 * dpotrs. LAPACKE_dpotrf checks its input for NaN as fbf__cholesky_decompose does; the solves
 * use LAPACKE_dpotrs_work, which, like fbf__cholesky_solve, does not scan the factor.
 */
enum { CHOL_RHS = 6 };

/* A stiffness-like matrix: points s_i uniform in the unit cube, off-diagonal -1/|s_i - s_j|, the
 * diagonal the sum of the row's weights (a dense graph Laplacian), plus 10^9 on every 100th
 * diagonal entry (the fixed vertices). rhs right-hand sides b[k*(n+1) + 1..n]. */
static void chol_problem(int n, double **a, double *b, int rhs)
{
    unsigned long long s = 0x2545F4914F6CDD1Dull ^ (unsigned long long)n;
    double *p = malloc(3 * (size_t)n * sizeof *p);
    int i, j, k;

    if (!p) return;
    for (i = 0; i < 3 * n; i++) p[i] = 0.5 * (uniform(&s) + 1.0);
    for (i = 1; i <= n; i++) a[i][i] = i % 100 == 1 ? FBF_PAPER_FIXED_DIAGONAL : 0.0;
    for (i = 1; i <= n; i++)
        for (j = 1; j < i; j++) {
            const double *u = p + 3 * (i - 1), *v = p + 3 * (j - 1);
            double w = 1.0 / sqrt((u[0] - v[0]) * (u[0] - v[0]) + (u[1] - v[1]) * (u[1] - v[1]) +
                                  (u[2] - v[2]) * (u[2] - v[2]));
            a[i][j] = a[j][i] = -w;
            a[i][i] += w;
            a[j][j] += w;
        }
    for (k = 0; k < rhs; k++)
        for (i = 1; i <= n; i++) b[(size_t)k * ((size_t)n + 1) + (size_t)i] = uniform(&s);
    free(p);
}

/* The timed series of each who (fiberfluid, OpenBLAS 1 thread, default threads): factor, one
 * solve, CHOL_RHS solves; time[w * CH_SERIES + s][r] for who w, series s and repeat r. b, x and xl
 * hold CHOL_RHS vectors; x1 and xl1 the single solve. */
enum { CH_F, CH_S, CH_M, CH_SERIES };

/* One timed LAPACK factor (t[CH_F]), solve of the first right-hand side (t[CH_S], into xl1) and
 * solve of all of them (t[CH_M], into xl). */
static int chol_lapack_run(int n, kernel_data *d, double *t)
{
    const size_t nn = (size_t)n * (size_t)n, row = (size_t)n * sizeof *d->xl;
    double t0;
    lapack_int info;
    int k;

    memcpy(d->at, d->at0, nn * sizeof *d->at);
    for (k = 0; k < CHOL_RHS; k++)
        memcpy(d->xl + (size_t)k * (size_t)n, d->b + (size_t)k * ((size_t)n + 1) + 1, row);
    memcpy(d->xl1, d->b + 1, row);
    t0 = now();
    info = LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'U', n, d->at, n);
    t[CH_F] = now() - t0;
    if (info != 0) return -1;
    t0 = now();
    info = LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', n, 1, d->at, n, d->xl1, n);
    t[CH_S] = now() - t0;
    if (info != 0) return -1;
    t0 = now();
    info = LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', n, CHOL_RHS, d->at, n, d->xl, n);
    t[CH_M] = now() - t0;
    return info == 0 ? 0 : -1;
}

/* The same for fiberfluid, into x1 and x. */
static int chol_fbf_run(int n, kernel_data *d, double *t)
{
    double *xs[CHOL_RHS];
    double t0;
    fbf_status s;
    int k;

    copy_matrix(n, d->a0, d->a);
    memcpy(d->x, d->b, CHOL_RHS * ((size_t)n + 1) * sizeof *d->x);
    memcpy(d->x1, d->b, ((size_t)n + 1) * sizeof *d->x1);
    for (k = 0; k < CHOL_RHS; k++) xs[k] = d->x + (size_t)k * ((size_t)n + 1);
    t0 = now();
    s = fbf__cholesky_decompose(d->a, n);
    t[CH_F] = now() - t0;
    if (s != FBF_OK) return -1;
    t0 = now();
    s = fbf__cholesky_solve(d->a, n, d->x1);
    t[CH_S] = now() - t0;
    if (s != FBF_OK) return -1;
    t0 = now();
    s = fbf__cholesky_solve_many(d->a, n, xs, CHOL_RHS);
    t[CH_M] = now() - t0;
    return s == FBF_OK ? 0 : -1;
}

/* The largest max_rel_diff over the single solve and the CHOL_RHS vectors. */
static double chol_diff(int n, const kernel_data *d)
{
    double m = max_rel_diff(n, d->x1, d->xl1);
    int k;
    for (k = 0; k < CHOL_RHS; k++)
        m = fmax(m, max_rel_diff(n, d->x + (size_t)k * ((size_t)n + 1),
                                 d->xl + (size_t)k * (size_t)n));
    return m;
}

/* Runs fiberfluid, OpenBLAS with 1 thread and OpenBLAS with its default threads in turn,
 * `repeats` times, and adds the medians to the table. */
static int chol_size(bench_table *t, const bench_options *o, int n)
{
    static const kernel_shape shape = {CHOL_RHS, 1, 0, 3 * CH_SERIES};
    const int reps = o->repeats;
    const double dn = (double)n;
    double run[3][CH_SERIES], diff = 0.0, med[3][CH_SERIES];
    kernel_data d;
    int r, ok, w, s;

    ok = kernel_data_alloc(&d, n, &shape, reps) == 0;
    if (ok) {
        chol_problem(n, d.a0, d.b, CHOL_RHS);
        to_lapack(n, d.a0, d.at0);
    }
    for (r = 0; r < reps && ok; r++) {
        ok = chol_fbf_run(n, &d, run[0]) == 0;
        openblas_set_num_threads(1);
        ok = ok && chol_lapack_run(n, &d, run[1]) == 0;
        if (ok) diff = fmax(diff, chol_diff(n, &d));
        openblas_set_num_threads(o->blas_threads);
        ok = ok && chol_lapack_run(n, &d, run[2]) == 0;
        for (w = 0; w < 3 && ok; w++)
            for (s = 0; s < CH_SERIES; s++) d.time[w * CH_SERIES + s][r] = run[w][s];
    }
    if (!ok) {
        fprintf(stderr, "cholesky: n = %d failed (allocation or factorization)\n", n);
    } else if (!(diff <= 1e-9)) {
        fprintf(stderr, "cholesky: n = %d: fiberfluid and LAPACK solutions differ by %.3g\n", n,
                diff);
        ok = 0;
    } else {
        for (w = 0; w < 3; w++)
            for (s = 0; s < CH_SERIES; s++) med[w][s] = median(d.time[w * CH_SERIES + s], reps);
        table_add(t, "cholesky", "decompose", n, dn * dn * dn / 3.0, med[0][CH_F], med[1][CH_F],
                  med[2][CH_F], diff);
        table_add(t, "cholesky", "solve", n, 2.0 * dn * dn, med[0][CH_S], med[1][CH_S],
                  med[2][CH_S], diff);
        table_add(t, "cholesky", "solve_many m=6", n, 2.0 * CHOL_RHS * dn * dn, med[0][CH_M],
                  med[1][CH_M], med[2][CH_M], diff);
    }
    kernel_data_free(&d);
    return ok ? 0 : -1;
}

static int bench_cholesky(bench_table *t, const bench_options *o)
{
    static const int sizes[] = {642, 2562}; /* vertices of icospheres 3 and 4: one K_d */
    int i, count = o->quick ? 1 : 2, rc = 0;
    for (i = 0; i < count; i++) rc |= chol_size(t, o, sizes[i]);
    return rc;
}

/* ---------------------------------------------------------------------------------------------
 * The sections, in the order of the table.
 */
typedef int (*kernel_section)(bench_table *t, const bench_options *o);

int bench_kernels(bench_table *t, const bench_options *o)
{
    static const kernel_section sections[] = {bench_lu, bench_cholesky};
    size_t s;
    int rc = 0;
    for (s = 0; s < sizeof sections / sizeof sections[0]; s++) rc |= sections[s](t, o);
    return rc;
}
