/*
 * Dense LU with partial pivoting on the paper's 1-based row-pointer matrices (fiberfluid/paper.h):
 * fbf_lu_decompose and fbf_lu_backsubstitute, the paper's routines, and fbf_matrix_alloc.
 *
 * Algorithm: recursive LU (Toledo 1997, as in LAPACK's dgetrf2), in place on a[1..n][1..n]. To
 * factor the columns [j0, je) of rows [j0, n], whose updates from earlier columns are done:
 *
 *     split at j1:  factor [j0, j1)                              (recursion)
 *                   apply its row swaps to the columns [j1, je)
 *                   U12 = L11^-1 A12    rows [j0, j1), columns [j1, je)   (trsm)
 *                   A22 -= L21 U12      rows [j1, n],  columns [j1, je)   (update)
 *                   factor [j1, je)                              (recursion)
 *                   apply its row swaps to the columns [j0, j1)
 *
 * down to panels of PANEL columns, factored column by column. A panel swaps rows only inside its
 * own columns; the recursion carries every swap to the other columns afterwards, in batches, so
 * that in the end each row interchange has moved whole rows (columns 1..n).
 *
 * Almost all flops are in the update and the panel steps, which are the kernels of
 * src/dense_kernels.c (one version per instruction set, chosen at run time). Nothing is
 * allocated by the factorization or the solve.
 */
#include "lu.h"

#include "common.h"
#include "dense_kernels.h"

#include "fiberfluid/paper.h"

#include <float.h>
#include <math.h>
#include <stdint.h>

/* PANEL: width of the column-by-column panels. TRSM_NC: columns per trsm block. */
enum { PANEL = FBF__DENSE_PANEL, TRSM_NC = 256 };

/* State of one factorization. */
typedef struct lu_ctx {
    double *const *a; /* rows a[1..n] */
    int n;
    int *indx;
    double sign; /* sign of the permutation so far */
    const fbf__dense_kernels *k;
} lu_ctx;

static int min_int(int x, int y) { return x < y ? x : y; }

/* ---------------------------------------------------------------------------------------------
 * The blocked operations.
 */

/* a[i][j] -= sum_{k0 <= k < k1} a[i][k] * a[k][j] for i in [i0, i1), j in [j0, j1). The column
 * range [k0, k1) lies left of [j0, j1) and the row range [k0, k1) above [i0, i1). */
static void update(const lu_ctx *c, int i0, int i1, int j0, int j1, int k0, int k1)
{
    fbf__dense_update(c->k, c->a, i0, i1, j0, j1, k0, k1);
}

/* Rows [k0, k1) of the columns [j0, j1) times L11^-1 (fbf__dense_trsm_small), recursively so that
 * most of the work is update(). */
static void trsm(const lu_ctx *c, int k0, int k1, int j0, int j1)
{
    int km, jb;
    if (j1 - j0 > TRSM_NC) { /* blocks of columns, each small enough to stay in cache */
        for (jb = j0; jb < j1; jb += TRSM_NC) trsm(c, k0, k1, jb, min_int(jb + TRSM_NC, j1));
        return;
    }
    if (k1 - k0 <= PANEL) {
        fbf__dense_trsm_small(c->k, c->a, k0, k1, j0, j1);
        return;
    }
    km = k0 + fbf__dense_split(k1 - k0);
    trsm(c, k0, km, j0, j1);
    update(c, km, k1, j0, j1, k0, km);
    trsm(c, km, k1, j0, j1);
}

/* Swaps the columns [c0, c1) of rows x and y. */
static void swap_rows(double *restrict x, double *restrict y, int c0, int c1)
{
    enum { W = 8 };
    int j = c0, t;
    for (; j + W <= c1; j += W)
        for (t = 0; t < W; t++) {
            double v = x[j + t];
            x[j + t] = y[j + t];
            y[j + t] = v;
        }
    for (; j < c1; j++) {
        double v = x[j];
        x[j] = y[j];
        y[j] = v;
    }
}

/* The row swaps of the steps [p0, p1), in order, on the columns [c0, c1). */
static void apply_swaps(const lu_ctx *c, int p0, int p1, int c0, int c1)
{
    int i;
    for (i = p0; i < p1; i++)
        if (c->indx[i] != i) swap_rows(c->a[i], c->a[c->indx[i]], c0, c1);
}

/* ---------------------------------------------------------------------------------------------
 * Panels and the recursion.
 */

/* Row of the largest |a[i][j]|, i in [j, n] (the first one on ties). */
static int pivot_row(double *const *a, int n, int j)
{
    int i, p = j;
    double best = fabs(a[j][j]);
    for (i = j + 1; i <= n; i++) {
        double v = fabs(a[i][j]);
        if (v > best) {
            best = v;
            p = i;
        }
    }
    return p;
}

/* max |a[i][j]| over the whole column j as it stands (U above the diagonal, candidates below). */
static double column_max(double *const *a, int n, int j)
{
    double m = 0.0;
    int i;
    for (i = 1; i <= n; i++) m = fabs(a[i][j]) > m ? fabs(a[i][j]) : m;
    return m;
}

/* Checks the pivot a[p][j] and swaps rows p and j inside the panel columns [j0, je). A pivot
 * counts as zero when |p| <= n eps max|column j|: relative to its own column, so that unknowns
 * of different units (displacements beside the 10^9 penalty, the pressure) are judged apart. */
static fbf_status place_pivot(lu_ctx *c, int j, int p, int j0, int je)
{
    const double piv = c->a[p][j];
    c->indx[j] = p;
    if (!fbf__is_finite(piv)) return FBF_E_NOT_FINITE;
    if (!(fabs(piv) > (double)c->n * DBL_EPSILON * column_max(c->a, c->n, j)))
        return FBF_E_SINGULAR;
    if (p != j) {
        swap_rows(c->a[j], c->a[p], j0, je);
        c->sign = -c->sign;
    }
    return FBF_OK;
}

/* Columns [j0, j0+w) column by column (w <= PANEL), rows [j0, n]. */
static fbf_status panel(lu_ctx *c, int j0, int w)
{
    int j, p = pivot_row(c->a, c->n, j0);
    for (j = j0; j < j0 + w; j++) {
        fbf_status s = place_pivot(c, j, p, j0, j0 + w);
        if (s != FBF_OK) return s;
        p = fbf__dense_eliminate(c->k, c->a, c->n, j, j0, j0 + w);
    }
    return FBF_OK;
}

/* Factors the columns [j0, j0+w), rows [j0, n]; see the top of the file. */
static fbf_status factor(lu_ctx *c, int j0, int w)
{
    const int je = j0 + w;
    int j1;
    fbf_status s;

    if (w <= PANEL) return panel(c, j0, w);
    j1 = j0 + fbf__dense_split(w);
    s = factor(c, j0, j1 - j0);
    if (s != FBF_OK) return s;
    apply_swaps(c, j0, j1, j1, je);
    trsm(c, j0, j1, j1, je);
    update(c, j1, c->n + 1, j1, je, j0, j1);
    s = factor(c, j1, je - j1);
    if (s != FBF_OK) return s;
    apply_swaps(c, j1, je, j0, j1);
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * Public entry points.
 */

fbf_status fbf__lu_decompose_version(double **a, int n, int *indx, double *d, int version)
{
    lu_ctx c;
    double amax;
    fbf_status s;
    int i;

    if (!a || !indx || n < 1) return FBF_E_INVALID_ARGUMENT;
    for (i = 1; i <= n; i++)
        if (!a[i]) return FBF_E_INVALID_ARGUMENT;
    c.k = fbf__dense_kernels_pick(version);
    if (!c.k) return FBF_E_UNSUPPORTED;
    if (d) *d = 1.0;
    s = fbf__dense_scan(c.k, a, n, &amax);
    if (s != FBF_OK) return s;

    c.a = a;
    c.n = n;
    c.indx = indx;
    c.sign = 1.0;
    s = factor(&c, 1, n);
    if (d) *d = c.sign;
    return s;
}

fbf_status fbf_lu_decompose(double **a, int n, int *indx, double *d)
{
    return fbf__lu_decompose_version(a, n, indx, d, 0);
}

/* Arguments of fbf_lu_backsubstitute: rows present, indx[i] in [i, n], nonzero diagonal of U,
 * finite b. */
static fbf_status check_solve_args(double *const *a, int n, const int *indx, const double *b)
{
    int i;
    if (!a || !indx || !b || n < 1) return FBF_E_INVALID_ARGUMENT;
    for (i = 1; i <= n; i++) {
        if (!a[i] || indx[i] < i || indx[i] > n) return FBF_E_INVALID_ARGUMENT;
        if (a[i][i] == 0.0) return FBF_E_SINGULAR;
    }
    for (i = 1; i <= n; i++)
        if (!fbf__is_finite(b[i])) return FBF_E_NOT_FINITE;
    return FBF_OK;
}

/* P A = L U, so A x = b is L y = P b (forward, unit diagonal), then U x = y (backward). */
fbf_status fbf_lu_backsubstitute(double *const *a, int n, const int *indx, double *b)
{
    fbf_status s = check_solve_args(a, n, indx, b);
    int i;

    if (s != FBF_OK) return s;
    for (i = 1; i <= n; i++) { /* b = P b: the swaps in the order they were made */
        double t = b[i];
        b[i] = b[indx[i]];
        b[indx[i]] = t;
    }
    for (i = 2; i <= n; i++) b[i] -= fbf__dot(a[i], b, 1, i);
    for (i = n; i >= 1; i--) b[i] = (b[i] - fbf__dot(a[i], b, i + 1, n + 1)) / a[i][i];
    for (i = 1; i <= n; i++)
        if (!fbf__is_finite(b[i])) return FBF_E_NOT_FINITE;
    return FBF_OK;
}

/* Rows of a stride that is a multiple of 8 doubles, placed so that column 1 of every row is
 * 64-byte aligned: the vector loops of the factorizations and solves then never split a cache
 * line. a[0] is the start of the block (row 0 is unused), which fbf_matrix_free releases. */
double **fbf_matrix_alloc(int n, const fbf_allocator *allocator)
{
    size_t m, stride, i, shift;
    double **a;
    double *block;

    if (n < 1) return NULL;
    m = (size_t)n + 1;
    stride = (m + 7) / 8 * 8;
    if (stride > (SIZE_MAX / sizeof(double) - 16) / m) return NULL;
    a = fbf__calloc(allocator, m, sizeof *a);
    if (!a) return NULL;
    block = fbf__calloc(allocator, m * stride + 8, sizeof *block);
    if (!block) {
        fbf__free(allocator, a);
        return NULL;
    }
    shift = fbf__align64_shift(block);
    a[0] = block;
    for (i = 1; i < m; i++) a[i] = block + shift + i * stride;
    return a;
}

void fbf_matrix_free(double **a, const fbf_allocator *allocator)
{
    if (!a) return;
    fbf__free(allocator, a[0]);
    fbf__free(allocator, a);
}
