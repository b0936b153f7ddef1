/*
 * fbf-bench: fiberfluid's solvers against OpenBLAS/LAPACKE on this machine (`make bench`).
 *
 *   fbf-bench [--quick] [--repeats N] [--json FILE]
 *
 * The kernel sections ("lu", "cholesky") add rows to the kernel table: a fiberfluid time, the same
 * operation in OpenBLAS with one thread (the reference of the ratio) and with its default thread
 * count, and how far the two answers are apart. Times are medians over the repeats; inputs are
 * copied fresh before every repeat, outside the timed region. To add a kernel section, write a
 * `static int bench_xxx(bench_table *, const bench_options *)` and list it in `sections` below.
 *
 * The "solvers" section (bench_solvers.c) runs the body's solvers on icospheres and real meshes
 * against OpenBLAS on the identical dense system and prints its own table; the targets
 * (bench_targets.c) follow, PASS or FAIL. --json writes all three.
 */
#define _POSIX_C_SOURCE 200809L

#include "bench.h"

#include "fiberfluid/paper.h"
#include "solver.h" /* private fbf__ kernels (the static library exports them) */

#include <lapacke.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

/* ---------------------------------------------------------------------------------------------
 * Timing, the kernel table.
 */
double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

/* Median of t[0..count-1] (sorts t). */
double median(double *t, int count)
{
    qsort(t, (size_t)count, sizeof *t, cmp_double);
    return count % 2 ? t[count / 2] : 0.5 * (t[count / 2 - 1] + t[count / 2]);
}

static void table_add(bench_table *t, const char *section, const char *operation, int n,
                      double flops, double fbf, double blas1, double blasn, double max_rel_diff)
{
    bench_row *r;
    if (t->count >= MAX_ROWS) return;
    r = &t->rows[t->count++];
    snprintf(r->section, sizeof r->section, "%s", section);
    snprintf(r->operation, sizeof r->operation, "%s", operation);
    r->n = n;
    r->flops = flops;
    r->fbf = fbf;
    r->blas1 = blas1;
    r->blasn = blasn;
    r->max_rel_diff = max_rel_diff;
}

const bench_row *table_find(const bench_table *t, const char *section, const char *operation,
                            int n)
{
    int i;
    for (i = 0; i < t->count; i++)
        if (t->rows[i].n == n && strcmp(t->rows[i].section, section) == 0 &&
            strcmp(t->rows[i].operation, operation) == 0)
            return &t->rows[i];
    return NULL;
}

static double gflops(const bench_row *r) { return r->flops > 0 ? 1e-9 * r->flops / r->fbf : 0; }

static void table_print(const bench_table *t, const bench_options *o, FILE *out)
{
    char blasn[32];
    int i;
    snprintf(blasn, sizeof blasn, "OpenBLAS %dt [s]", o->blas_threads);
    fprintf(out, "\n%-8s %-15s %6s %15s %8s %15s %7s %15s %13s\n", "section", "operation", "n",
            "fiberfluid [s]", "GFLOP/s", "OpenBLAS 1t [s]", "ratio", blasn, "max rel diff");
    for (i = 0; i < t->count; i++) {
        const bench_row *r = &t->rows[i];
        fprintf(out, "%-8s %-15s %6d %15.6f %8.1f %15.6f %7.2f %15.6f %13.2e\n", r->section,
                r->operation, r->n, r->fbf, gflops(r), r->blas1, r->fbf / r->blas1, r->blasn,
                r->max_rel_diff);
    }
    fprintf(out, "ratio = fiberfluid / OpenBLAS single thread (below 1: fiberfluid is faster)\n");
}

/* ---------------------------------------------------------------------------------------------
 * The machine.
 */
typedef struct machine_info {
    char system[256]; /* uname: sysname release machine */
    char cpu[256];    /* "model name" of /proc/cpuinfo */
    int cores;        /* logical processors in /proc/cpuinfo */
    char blas[256];   /* openblas_get_config() */
    char simd[64];    /* vector extensions fiberfluid's LU can use here */
    double memory_gb; /* physical memory */
} machine_info;

static void machine_read(machine_info *m)
{
    struct utsname u;
    char line[512];
    FILE *f;
    const char *cfg = openblas_get_config();

    snprintf(m->system, sizeof m->system, "unknown");
    snprintf(m->cpu, sizeof m->cpu, "unknown");
    m->cores = 0;
    if (uname(&u) == 0)
        snprintf(m->system, sizeof m->system, "%s %s %s", u.sysname, u.release, u.machine);
    f = fopen("/proc/cpuinfo", "r");
    if (f) {
        while (fgets(line, sizeof line, f)) {
            char *colon = strchr(line, ':');
            if (strncmp(line, "processor", 9) == 0) m->cores++;
            if (strncmp(line, "model name", 10) == 0 && colon && m->cores == 1) {
                colon += strspn(colon + 1, " \t") + 1;
                colon[strcspn(colon, "\n")] = '\0';
                snprintf(m->cpu, sizeof m->cpu, "%s", colon);
            }
        }
        fclose(f);
    }
    snprintf(m->blas, sizeof m->blas, "%s", cfg ? cfg : "unknown");
    m->memory_gb = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE) / 1e9;
    snprintf(m->simd, sizeof m->simd, "baseline");
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
    __builtin_cpu_init();
    snprintf(m->simd, sizeof m->simd, "sse2%s%s%s", __builtin_cpu_supports("avx2") ? " avx2" : "",
             __builtin_cpu_supports("fma") ? " fma" : "",
             __builtin_cpu_supports("avx512f") ? " avx512f" : "");
#endif
}

#ifdef __VERSION__
#define COMPILER "cc " __VERSION__
#else
#define COMPILER "unknown"
#endif

static void machine_print(const machine_info *m, const bench_options *o, FILE *out)
{
    fprintf(out,
            "machine : %s\ncpu     : %s\ncores   : %d\nmemory  : %.1f GB\nsimd    : %s\n"
            "compiler: %s\nOpenBLAS: %s (default %d threads)\n",
            m->system, m->cpu, m->cores, m->memory_gb, m->simd, COMPILER, m->blas,
            o->blas_threads);
    fprintf(out, "timing  : median of %d runs, inputs copied before each run (not timed); "
                 "solvers: at most 3 runs above N = 1200, 1 above N = 3000\n",
            o->repeats);
}

/* JSON string without quotes or backslashes inside (they become '_'). */
void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) fputc(*s == '"' || *s == '\\' || (unsigned char)*s < 32 ? '_' : *s, f);
    fputc('"', f);
}

/* Everything the run measured: the machine, the kernel table ("rows"), the solver table
 * ("solvers") and the targets. */
typedef struct bench_results {
    bench_table kernels;
    solver_table solvers;
    cull_table culling;
    bench_target targets[MAX_TARGETS];
    int target_count;
} bench_results;

static int results_write_json(const bench_results *res, const machine_info *m,
                              const bench_options *o, const char *path)
{
    const bench_table *t = &res->kernels;
    FILE *f = fopen(path, "w");
    int i;
    if (!f) return -1;
    fprintf(f, "{\n  \"fiberfluid\": \"%s\",\n  \"machine\": {\"system\": ", FBF_VERSION_STRING);
    json_string(f, m->system);
    fprintf(f, ", \"cpu\": ");
    json_string(f, m->cpu);
    fprintf(f, ", \"cores\": %d, \"memory_gb\": %.3g, \"simd\": ", m->cores, m->memory_gb);
    json_string(f, m->simd);
    fprintf(f, ", \"openblas\": ");
    json_string(f, m->blas);
    fprintf(f, ", \"openblas_threads\": %d},\n  \"repeats\": %d,\n  \"rows\": [\n",
            o->blas_threads, o->repeats);
    for (i = 0; i < t->count; i++) {
        const bench_row *r = &t->rows[i];
        fprintf(f, "    {\"section\": ");
        json_string(f, r->section);
        fprintf(f, ", \"operation\": ");
        json_string(f, r->operation);
        fprintf(f,
                ", \"n\": %d, \"flops\": %.6g, \"fiberfluid_s\": %.9g, \"openblas_1t_s\": %.9g, "
                "\"openblas_default_s\": %.9g, \"ratio_1t\": %.6g, \"max_rel_diff\": %.3g}%s\n",
                r->n, r->flops, r->fbf, r->blas1, r->blasn, r->fbf / r->blas1, r->max_rel_diff,
                i + 1 < t->count ? "," : "");
    }
    fprintf(f, "  ],\n");
    solver_table_json(&res->solvers, f);
    fprintf(f, ",\n");
    cull_table_json(&res->culling, f);
    fprintf(f, ",\n");
    targets_json(res->targets, res->target_count, f);
    fprintf(f, "\n}\n");
    return fclose(f) == 0 ? 0 : -1;
}

/* ---------------------------------------------------------------------------------------------
 * Section "lu": fbf_lu_decompose / fbf_lu_backsubstitute against LAPACKE_dgetrf / dgetrs.
 */

/* Deterministic uniform numbers in [-1, 1) (xorshift64). */
static double uniform(unsigned long long *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return (double)(*s >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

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

/* The same matrix for LAPACK: the row-major a is A^T in column-major order, so dgetrf factors
 * A^T and dgetrs with 'T' solves A x = b; no transposition is timed on either side. */
static void lu_to_lapack(int n, double *const *a, double *at)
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

/* The buffers of one size, and the times: time[s][r] for series s and repeat r. */
enum { FBF_F, FBF_S, BLAS1_F, BLAS1_S, BLASN_F, BLASN_S, SERIES };

typedef struct lu_data {
    double **a0, **a;  /* the problem and fiberfluid's copy (1-based) */
    double *at0, *at;  /* the same for LAPACK (column-major A^T) */
    double *b, *x, *xl; /* right-hand side [1..n], fiberfluid's x [1..n], LAPACK's x [0..n-1] */
    int *indx;
    lapack_int *ipiv;
    double *time[SERIES];
} lu_data;

static void lu_data_free(lu_data *d)
{
    int s;
    fbf_matrix_free(d->a0, NULL);
    fbf_matrix_free(d->a, NULL);
    free(d->at0);
    free(d->at);
    free(d->b);
    free(d->x);
    free(d->xl);
    free(d->indx);
    free(d->ipiv);
    for (s = 0; s < SERIES; s++) free(d->time[s]);
}

static int lu_data_alloc(lu_data *d, int n, int repeats)
{
    const size_t m = (size_t)n + 1, nn = (size_t)n * (size_t)n;
    int s, ok;
    d->a0 = fbf_matrix_alloc(n, NULL);
    d->a = fbf_matrix_alloc(n, NULL);
    d->at0 = malloc(nn * sizeof *d->at0);
    d->at = malloc(nn * sizeof *d->at);
    d->b = malloc(m * sizeof *d->b);
    d->x = malloc(m * sizeof *d->x);
    d->xl = malloc(m * sizeof *d->xl);
    d->indx = malloc(m * sizeof *d->indx);
    d->ipiv = malloc(m * sizeof *d->ipiv);
    ok = d->a0 && d->a && d->at0 && d->at && d->b && d->x && d->xl && d->indx && d->ipiv;
    for (s = 0; s < SERIES; s++) {
        d->time[s] = malloc((size_t)repeats * sizeof *d->time[s]);
        ok = ok && d->time[s];
    }
    return ok ? 0 : -1;
}

/* Runs fiberfluid, OpenBLAS with 1 thread and OpenBLAS with its default threads in turn,
 * `repeats` times, and adds the medians to the table. */
static int lu_size(bench_table *t, const bench_options *o, int n)
{
    const int reps = o->repeats;
    const double dn = (double)n;
    lu_data d;
    double diff = 0.0;
    double **tm = d.time;
    int r, ok;

    memset(&d, 0, sizeof d);
    ok = lu_data_alloc(&d, n, reps) == 0;
    if (ok) {
        lu_problem(n, d.a0, d.b);
        lu_to_lapack(n, d.a0, d.at0);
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
    lu_data_free(&d);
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

/* The buffers of one size and the times: time[w * CH_SERIES + s][r] for who w (fiberfluid,
 * OpenBLAS 1 thread, default threads), series s and repeat r. b and x hold CHOL_RHS vectors of
 * n+1 doubles (1-based), xl as many of n (0-based); x1 and xl1 the single solve. */
enum { CH_F, CH_S, CH_M, CH_SERIES };
typedef struct chol_data {
    double **a0, **a; /* the problem and fiberfluid's copy (1-based) */
    double *at0, *at; /* the same for LAPACK: column-major, its upper triangle is our lower */
    double *b, *x, *xl, *x1, *xl1;
    double *time[3 * CH_SERIES];
} chol_data;

static void chol_data_free(chol_data *d)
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
    for (s = 0; s < 3 * CH_SERIES; s++) free(d->time[s]);
}

static int chol_data_alloc(chol_data *d, int n, int repeats)
{
    const size_t m = (size_t)n + 1, v = CHOL_RHS * m, nn = (size_t)n * (size_t)n;
    int s, ok;
    d->a0 = fbf_matrix_alloc(n, NULL);
    d->a = fbf_matrix_alloc(n, NULL);
    d->at0 = malloc(nn * sizeof *d->at0);
    d->at = malloc(nn * sizeof *d->at);
    d->b = calloc(v, sizeof *d->b);
    d->x = calloc(v, sizeof *d->x);
    d->xl = calloc(v, sizeof *d->xl);
    d->x1 = calloc(m, sizeof *d->x1);
    d->xl1 = calloc(m, sizeof *d->xl1);
    ok = d->a0 && d->a && d->at0 && d->at && d->b && d->x && d->xl && d->x1 && d->xl1;
    for (s = 0; s < 3 * CH_SERIES; s++) {
        d->time[s] = malloc((size_t)repeats * sizeof *d->time[s]);
        ok = ok && d->time[s];
    }
    return ok ? 0 : -1;
}

/* One timed LAPACK factor (t[CH_F]), solve of the first right-hand side (t[CH_S], into xl1) and
 * solve of all of them (t[CH_M], into xl). */
static int chol_lapack_run(int n, chol_data *d, double *t)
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
static int chol_fbf_run(int n, chol_data *d, double *t)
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
static double chol_diff(int n, const chol_data *d)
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
    const int reps = o->repeats;
    const double dn = (double)n;
    double run[3][CH_SERIES], diff = 0.0, med[3][CH_SERIES];
    chol_data d;
    int r, ok, w, s;

    memset(&d, 0, sizeof d);
    ok = chol_data_alloc(&d, n, reps) == 0;
    if (ok) {
        chol_problem(n, d.a0, d.b, CHOL_RHS);
        lu_to_lapack(n, d.a0, d.at0);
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
    chol_data_free(&d);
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
 * Driver.
 */
typedef int (*bench_section)(bench_table *t, const bench_options *o);

static void usage(FILE *out)
{
    fprintf(out, "usage: fbf-bench [--quick] [--repeats N] [--json FILE]\n"
                 "  --quick      only the small sizes: n = 487 and 642 kernels, icosphere-162 and\n"
                 "               ball.obj solvers (CI)\n"
                 "  --repeats N  timed runs per measurement, median reported (default 5; the\n"
                 "               solvers use at most 3 above N = 1200 and 1 above N = 3000)\n"
                 "  --json FILE  also write the tables and targets as JSON\n"
                 "environment: FBF_MESHES, the folder of the real meshes (default "
                 "../shared/meshes)\n");
}

static int parse_options(int argc, char **argv, bench_options *o, const char **json)
{
    const char *meshes = getenv("FBF_MESHES");
    int i;
    o->quick = 0;
    o->repeats = 5;
    o->meshes = meshes && meshes[0] ? meshes : "../shared/meshes";
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0) {
            o->quick = 1;
        } else if (strcmp(argv[i], "--json") == 0 && i + 1 < argc) {
            *json = argv[++i];
        } else if (strcmp(argv[i], "--repeats") == 0 && i + 1 < argc && atoi(argv[i + 1]) > 0) {
            o->repeats = atoi(argv[++i]);
        } else {
            usage(strcmp(argv[i], "--help") == 0 ? stdout : stderr);
            return strcmp(argv[i], "--help") == 0 ? 0 : 2;
        }
    }
    return -1;
}

int main(int argc, char **argv)
{
    static const bench_section sections[] = {bench_lu, bench_cholesky};
    static bench_results res;
    bench_options o;
    machine_info m;
    const char *json = NULL;
    size_t s;
    int rc = parse_options(argc, argv, &o, &json);

    if (rc >= 0) return rc;
    rc = 0;
    o.blas_threads = openblas_get_num_threads();
    machine_read(&m);
    machine_print(&m, &o, stdout);

    /* The solvers first: their children then inherit a parent that has not run OpenBLAS yet. */
    rc |= bench_solvers(&res.solvers, &o);
    for (s = 0; s < sizeof sections / sizeof sections[0]; s++)
        rc |= sections[s](&res.kernels, &o);
    rc |= bench_cull(&res.culling, &o);
    table_print(&res.kernels, &o, stdout);
    solver_table_print(&res.solvers, stdout);
    cull_table_print(&res.culling, stdout);
    res.target_count = targets_evaluate(&res.kernels, &res.solvers, &o, res.targets);
    res.target_count = cull_targets(&res.culling, res.targets, res.target_count);
    targets_print(res.targets, res.target_count, stdout);
    if (json && results_write_json(&res, &m, &o, json) != 0) {
        fprintf(stderr, "fbf-bench: cannot write %s\n", json);
        rc = 1;
    }
    return rc ? 1 : 0;
}
