/*
 * Dense Cholesky A = L L^T on the paper's 1-based row-pointer matrices (fiberfluid/paper.h), in
 * place in the lower triangle (contract in cholesky.h).
 *
 * Algorithm: the recursion of src/lu.c without pivoting. To factor the columns [j0, je) of the
 * rows [j0, n], whose updates from the columns left of j0 are done:
 *
 *     split at j1:  factor [j0, j1)                                       (recursion)
 *                   A22 -= L21 L21^T   rows [j1, n], columns [j1, je), j <= i   (update)
 *                   factor [j1, je)                                       (recursion)
 *
 * down to panels of PANEL columns. The U12 of the LU is L21^T here, so no triangular solve is
 * needed for it: a panel factors its small diagonal triangle L11 and then solves every row below
 * against L11 (one pass over the rows). Almost all flops are in the update, the register-tiled
 * kernel of src/dense_kernels.c with its run-time choice of instruction set
 * (fbf__dense_update_lower): it packs strips of L21^T from the rows of L21 and leaves everything
 * above the diagonal alone.
 *
 * The solves go over the rows of L only: forward y_i = (b_i - L[i][1..i-1] . y) / L_ii, then
 * backward by rows too, x_i = y_i / L_ii and y[1..i-1] -= x_i L[i][1..i-1]. Each pass reads L
 * once for up to MB right-hand sides, in tiles of a few rows whose dot products and axpys over
 * the columns left of the tile load each vector element once for the tile, through the dense
 * kernels (fbf__dense_dots, fbf__dense_axpys, again one version per instruction set). Every
 * right-hand side gets the same operations however many are solved together.
 *
 * The factorization and the solves allocate nothing and never read or write the strict upper
 * triangle, so the matrix may be stored as its lower triangle alone (fbf__lower_alloc).
 */
#include "cholesky.h"

#include "dense_kernels.h"
#include "common.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

/* PANEL: width of the panels factored directly (as in lu.c). */
enum { PANEL = FBF__DENSE_PANEL };

/* State of one factorization. */
typedef struct chol_ctx {
    double *const *a;             /* rows a[1..n] */
    int n;
    double eps_n;                 /* n eps: a pivot must be > n eps a_jj (its own diagonal) */
    const fbf__dense_kernels *k;  /* the update kernels */
} chol_ctx;

/* ---------------------------------------------------------------------------------------------
 * Panels.
 */

/* The triangle L11 of a panel, copied (0-based), and the reciprocals of its diagonal. */
typedef struct panel_l11 {
    double l[PANEL][PANEL];
    double inv[PANEL];
} panel_l11;

/* r[0..w) becomes r L11^-T: r[q] = (r[q] - sum_{p < q} r[p] l[q][p]) * inv[q], q ascending. */
static void solve_row(double *restrict r, const panel_l11 *t, int w)
{
    int q, p;
    for (q = 0; q < w; q++) {
        double x = r[q];
        for (p = 0; p < q; p++) x -= r[p] * t->l[q][p];
        r[q] = x * t->inv[q];
    }
}

/* solve_row on the full width for the rows [i0, i1) of a, at the columns [j0, j0+PANEL): W rows
 * at a time, copied into x (transposed) so that their independent recurrences interleave and
 * vectorise across the rows. The operations on each row are those of solve_row, in its order. */
static void solve_rows_full(double *const *a, int i0, int i1, int j0, const panel_l11 *t)
{
    enum { W = 4 };
    double x[PANEL][W];
    int i, r, q, p;

    for (i = i0; i + W <= i1; i += W) {
        for (r = 0; r < W; r++)
            for (q = 0; q < PANEL; q++) x[q][r] = a[i + r][j0 + q];
        FBF__UNROLL
        for (q = 0; q < PANEL; q++) {
            FBF__UNROLL
            for (p = 0; p < q; p++)
                for (r = 0; r < W; r++) x[q][r] -= x[p][r] * t->l[q][p];
            for (r = 0; r < W; r++) x[q][r] *= t->inv[q];
        }
        for (r = 0; r < W; r++)
            for (q = 0; q < PANEL; q++) a[i + r][j0 + q] = x[q][r];
    }
    for (; i < i1; i++) solve_row(a[i] + j0, t, PANEL);
}

/* The original diagonal a_jj = L_jj^2 + sum_k<j L_jk^2: the pivot d plus row j of L so far. */
static double original_diagonal(const double *row, int j, double d)
{
    int k;
    for (k = 1; k < j; k++) d += row[k] * row[k];
    return d;
}

/* Row q of the panel's triangle, r = a[j0+q] + j0: its entries left of the diagonal, then the
 * pivot d = r[q] - sum r[p]^2, checked before r[q] = sqrt(d): d must exceed n eps a_jj, relative
 * to its own row so that unknowns of different scales (10^9 penalties beside small stiffnesses)
 * are judged apart, as in lu.c (the test also refuses NaN). The row goes into t. */
static fbf_status triangle_row(const chol_ctx *c, double *r, int j0, int q, panel_l11 *t)
{
    double d;
    int p;

    solve_row(r, t, q);
    d = r[q];
    for (p = 0; p < q; p++) d -= r[p] * r[p];
    if (!(d > 0.0) || !(d > c->eps_n * original_diagonal(c->a[j0 + q], j0 + q, d)))
        return FBF_E_SINGULAR;
    r[q] = sqrt(d);
    t->inv[q] = 1.0 / r[q];
    for (p = 0; p <= q; p++) t->l[q][p] = r[p];
    return FBF_OK;
}

/* Columns [j0, j0+w) of the rows [j0, n], w <= PANEL: the triangle L11 row by row, then every
 * row below solved against it. */
static fbf_status panel(const chol_ctx *c, int j0, int w)
{
    panel_l11 t = {{{0.0}}, {0.0}};
    int q, i;

    for (q = 0; q < w; q++) {
        fbf_status s = triangle_row(c, c->a[j0 + q] + j0, j0, q, &t);
        if (s != FBF_OK) return s;
    }
    if (w == PANEL)
        solve_rows_full(c->a, j0 + w, c->n + 1, j0, &t);
    else
        for (i = j0 + w; i <= c->n; i++) solve_row(c->a[i] + j0, &t, w);
    return FBF_OK;
}

/* Factors the columns [j0, j0+w) of the rows [j0, n]; see the top of the file. */
static fbf_status factor(const chol_ctx *c, int j0, int w)
{
    const int je = j0 + w;
    int j1;
    fbf_status s;

    if (w <= PANEL) return panel(c, j0, w);
    j1 = j0 + fbf__dense_split(w);
    s = factor(c, j0, j1 - j0);
    if (s != FBF_OK) return s;
    fbf__dense_update_lower(c->k, c->a, j1, c->n + 1, j1, je, j0, j1);
    return factor(c, j1, je - j1);
}

/* ---------------------------------------------------------------------------------------------
 * Packed storage.
 */

/* Row i holds columns 1..i rounded up to a multiple of 8, rows back to back with column 1 of each
 * 64-byte aligned: half the memory of fbf_matrix_alloc, and a factor that streams through the
 * cache without the gaps of the unused upper triangle. */
double **fbf__lower_alloc(int n, const fbf_allocator *allocator)
{
    size_t m, total = 0, shift, i;
    double **a;
    double *block;

    if (n < 1) return NULL;
    m = (size_t)n + 1;
    for (i = 1; i < m; i++) {
        const size_t len = (i + 7) / 8 * 8;
        if (total > SIZE_MAX / sizeof(double) - 8 - len) return NULL;
        total += len;
    }
    a = fbf__calloc(allocator, m, sizeof *a);
    if (!a) return NULL;
    block = fbf__calloc(allocator, total + 8, sizeof *block); /* + 8: room for the shift */
    if (!block) {
        fbf__free(allocator, a);
        return NULL;
    }
    shift = fbf__align64_shift(block);
    a[0] = block;
    for (i = 1, total = 0; i < m; i++) {
        a[i] = block + shift + total;
        total += (i + 7) / 8 * 8;
    }
    return a;
}

/* ---------------------------------------------------------------------------------------------
 * Factorization entry points.
 */

fbf_status fbf__cholesky_decompose_version(double **a, int n, int version)
{
    chol_ctx c;
    double amax;
    fbf_status s;
    int i;

    if (!a || n < 1) return FBF_E_INVALID_ARGUMENT;
    for (i = 1; i <= n; i++)
        if (!a[i]) return FBF_E_INVALID_ARGUMENT;
    c.k = fbf__dense_kernels_pick(version);
    if (!c.k) return FBF_E_UNSUPPORTED;
    s = fbf__dense_scan_lower(c.k, a, n, &amax); /* NaN and infinity in the lower triangle */
    if (s != FBF_OK) return s;

    c.a = a;
    c.n = n;
    c.eps_n = (double)n * DBL_EPSILON;
    return factor(&c, 1, n);
}

fbf_status fbf__cholesky_decompose(double **a, int n)
{
    return fbf__cholesky_decompose_version(a, n, 0);
}

/* ---------------------------------------------------------------------------------------------
 * Solves.
 */

/* The solves take the right-hand sides MB at a time (one pass over L for up to MB of them) and
 * the rows of L in tiles of R = fbf__dense_solve_rows rows (8 with AVX-512): the dense kernels
 * handle the full blocks of 8 columns left of a tile for all its rows at once, each element of
 * a vector loaded once for the tile, and the few columns from there to the diagonal are done here
 * row by row. */
enum { MB = FBF__SOLVE_G, R_MAX = 8 };

static int min_int(int x, int y) { return x < y ? x : y; }

/* The end of the full blocks of 8 columns left of column i0: 1 + 8 floor((i0 - 1) / 8). */
static int full_blocks_end(int i0) { return 1 + (i0 - 1) / 8 * 8; }

/* Forward substitution on the rows [i0, i0 + nr) for g <= MB vectors x, solved before i0:
 * x[v][i] = (x[v][i] - L[i][1..i-1] . x[v]) / L_ii. */
/* rows[q] = l[i0 + q] for q < nr, and acc the 8 partial sums of rows[q] . x[v] over the full
 * blocks of 8 columns left of the tile (up to full_blocks_end(i0)). */
static void tile_dots(const fbf__dense_kernels *k, double *const *l, int i0, int nr,
                      double *const *x, int g, const double **rows, double *acc)
{
    int q;
    for (q = 0; q < nr; q++) {
        rows[q] = l[i0 + q];
        memset(acc + 8 * MB * q, 0, 8 * (size_t)g * sizeof(double));
    }
    fbf__dense_dots(k, rows, nr, x, 1, full_blocks_end(i0), g, acc);
}

static void forward_tile(const fbf__dense_kernels *k, double *const *l, int i0, int nr,
                         double *const *x, int g)
{
    double acc[R_MAX * MB * 8];
    const double *rows[R_MAX] = {NULL};
    const int jf = full_blocks_end(i0);
    int q, v, j;

    tile_dots(k, l, i0, nr, x, g, rows, acc);
    for (q = 0; q < nr; q++) {
        const int i = i0 + q;
        for (v = 0; v < g; v++) {
            double dot = fbf__sum8(acc + 8 * (MB * q + v));
            for (j = jf; j < i; j++) dot += rows[q][j] * x[v][j];
            x[v][i] = (x[v][i] - dot) / rows[q][i];
        }
    }
}

/* Backward substitution on the rows [i0, i0 + nr), descending, for g <= MB vectors x, solved
 * from i0 + nr on: x[v][i] /= L_ii, then x[v][1..i-1] -= x[v][i] L[i][1..i-1], here down to
 * the full blocks, then for those with all the tile's rows at once (every x[v][j] still gets
 * its subtractions with i descending). */
static void backward_tile(const fbf__dense_kernels *k, double *const *l, int i0, int nr,
                          double *const *x, int g)
{
    double y[R_MAX * MB];
    const double *rows[R_MAX] = {NULL};
    const int jf = full_blocks_end(i0);
    int q, v, j;

    for (q = 0; q < nr; q++) rows[q] = l[i0 + q];
    for (q = nr - 1; q >= 0; q--) {
        const int i = i0 + q;
        for (v = 0; v < g; v++) {
            const double xi = x[v][i] / rows[q][i];
            x[v][i] = y[MB * q + v] = xi;
            for (j = jf; j < i; j++) x[v][j] -= xi * rows[q][j];
        }
    }
    fbf__dense_axpys(k, rows, nr, x, 1, jf, g, y);
}

/* y[v] += A x[v] on the rows [i0, i0 + nr) of the lower triangle of a symmetric A: the row's
 * dot products for y[v][i], and the row scaled by x[v][i] into y[v][1..i-1] (A's upper part). */
static void multiply_tile(const fbf__dense_kernels *k, double *const *l, int i0, int nr,
                          double *const *x, double *const *y, int g)
{
    double acc[R_MAX * MB * 8], coef[R_MAX * MB];
    const double *rows[R_MAX] = {NULL};
    const int jf = full_blocks_end(i0);
    int q, v, j;

    tile_dots(k, l, i0, nr, x, g, rows, acc);
    for (q = 0; q < nr; q++) {
        const int i = i0 + q;
        for (v = 0; v < g; v++) {
            const double xi = x[v][i];
            double dot = fbf__sum8(acc + 8 * (MB * q + v)) + rows[q][i] * xi;
            for (j = jf; j < i; j++) {
                dot += rows[q][j] * x[v][j];
                y[v][j] += rows[q][j] * xi;
            }
            y[v][i] += dot;
            coef[MB * q + v] = -xi;
        }
    }
    fbf__dense_axpys(k, rows, nr, y, 1, jf, g, coef);
}

void fbf__lower_multiply(double *const *l, int n, double *const *x, double *const *y, int g)
{
    const fbf__dense_kernels *kern = fbf__dense_kernels_pick(0);
    const int r = min_int(fbf__dense_solve_rows(kern), R_MAX);
    int i, k;
    for (k = 0; k < g; k++) memset(y[k] + 1, 0, (size_t)n * sizeof(double));
    for (i = 1; i <= n; i += r) multiply_tile(kern, l, i, min_int(r, n + 1 - i), x, y, g);
}

/* Arguments of the solves: rows present, diagonal of L finite and > 0, finite right-hand
 * sides. */
static fbf_status check_solve_args(double *const *l, int n, double *const *b, int m)
{
    int i, k;
    if (!l || !b || n < 1 || m < 1) return FBF_E_INVALID_ARGUMENT;
    for (i = 1; i <= n; i++)
        if (!l[i]) return FBF_E_INVALID_ARGUMENT;
    for (k = 0; k < m; k++)
        if (!b[k]) return FBF_E_INVALID_ARGUMENT;
    for (i = 1; i <= n; i++)
        if (!(l[i][i] > 0.0) || !fbf__is_finite(l[i][i])) return FBF_E_SINGULAR;
    for (k = 0; k < m; k++)
        for (i = 1; i <= n; i++)
            if (!fbf__is_finite(b[k][i])) return FBF_E_NOT_FINITE;
    return FBF_OK;
}

/* L y = b, then L^T x = y, MB right-hand sides per pass, in tiles of r rows; the arguments
 * checked by the caller. FBF_E_NOT_FINITE when a solution overflows. */
static fbf_status solve_passes(const fbf__dense_kernels *kern, double *const *l, int n,
                               double *const *b, int m)
{
    const int r = min_int(fbf__dense_solve_rows(kern), R_MAX);
    int i, k;
    for (k = 0; k < m; k += MB) {
        const int g = min_int(MB, m - k);
        for (i = 1; i <= n; i += r) forward_tile(kern, l, i, min_int(r, n + 1 - i), b + k, g);
        for (i = 1 + (n - 1) / r * r; i >= 1; i -= r)
            backward_tile(kern, l, i, min_int(r, n + 1 - i), b + k, g);
    }
    for (k = 0; k < m; k++)
        for (i = 1; i <= n; i++)
            if (!fbf__is_finite(b[k][i])) return FBF_E_NOT_FINITE;
    return FBF_OK;
}

fbf_status fbf__cholesky_solve_many_version(double *const *l, int n, double *const *b, int m,
                                            int version)
{
    const fbf__dense_kernels *kern;
    fbf_status s = check_solve_args(l, n, b, m);
    if (s != FBF_OK) return s;
    kern = fbf__dense_kernels_pick(version);
    if (!kern) return FBF_E_UNSUPPORTED;
    return solve_passes(kern, l, n, b, m);
}

fbf_status fbf__cholesky_solve_factored(double *const *l, int n, double *const *b, int m)
{
    return solve_passes(fbf__dense_kernels_pick(0), l, n, b, m);
}

fbf_status fbf__cholesky_solve_many(double *const *l, int n, double *const *b, int m)
{
    return fbf__cholesky_solve_many_version(l, n, b, m, 0);
}

fbf_status fbf__cholesky_solve(double *const *l, int n, double *b)
{
    double *bs[1];
    bs[0] = b;
    return fbf__cholesky_solve_many(l, n, bs, 1);
}
