/*
 * Dense LU with partial pivoting on the paper's 1-based row-pointer matrices (fiberfluid/paper.h).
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
 * Almost all flops are in update(): it copies a KC x NR strip of U12 into a buffer on the stack
 * (L1-resident) and multiplies MR rows of L21 at a time into an MR x NR tile of A22 held in
 * registers. The hot loops are plain C with constant trip counts, which GCC vectorises at -O2.
 * On x86 with GCC or Clang they are compiled three times (AVX-512, AVX2+FMA, baseline SSE2) and
 * the version the CPU supports is chosen at run time; -DFBF_LU_NO_DISPATCH keeps only the
 * baseline. Nothing is allocated.
 *
 * The same kernels serve the Cholesky factorization (src/cholesky.c) through
 * fbf__dense_update_lower: there U12 = L21^T is packed from the rows of L21 (transposed) and
 * only the lower triangle of A22 is updated (see solver.h). Its solves use the multi-vector dot
 * products and axpys (fbf__dense_dots, fbf__dense_axpys), compiled per version likewise.
 */
#include "internal.h"
#include "solver.h"

#include "fiberfluid/paper.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * Compiler helpers (all optional: without them the code is plain C99 and still correct).
 */
#if defined(__GNUC__)
#define LU_INLINE __attribute__((always_inline)) inline
#else
#define LU_INLINE inline
#endif

#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__)) && \
    !defined(FBF_LU_NO_DISPATCH)
#define LU_X86_DISPATCH 1
#endif

/* Tuning (measured on a Xeon with AVX-512 at n = 1927). MR_MAX x NR_MAX: the largest register
 * tile of any version. KC: depth of one packed strip (KC*NR doubles, 32 KB for NR = 16: L1).
 * MC: rows of L21 swept per packed strip (MC*KC doubles, 512 KB: L2). PANEL: width of the
 * column-by-column panels and of the triangles solved directly. TRSM_NC: columns per trsm block.
 * The stack holds at most one strip and two tiles (about 34 KB). */
enum { MR_MAX = 8, NR_MAX = 16, KC = 256, MC = 256, PANEL = 8, TRSM_NC = 256 };

static const double zeros[KC] = {0.0}; /* the rows of L21 past its end, for a partial tile */

/* Private (for the tests): fbf_lu_decompose with a chosen version of the kernels, 0 automatic,
 * 1 baseline C, 2 AVX2+FMA, 3 AVX-512; FBF_E_UNSUPPORTED when this build or CPU lacks it. */
fbf_status fbf__lu_decompose_version(double **a, int n, int *indx, double *d, int version);

struct lu_ctx;

typedef void (*lu_strip_fn)(const struct lu_ctx *c, int i0, int i1, int k0, int kc, int j0,
                            int nc);

/* The operations compiled once per instruction set (see LU_VERSION below); the struct is the
 * opaque fbf__dense_kernels of solver.h. */
typedef struct fbf__dense_kernels {
    /* A22 -= L21 U12 for rows [i0, i1), columns [j0, j0+nc) (nc <= nr), depth [k0, k0+kc). */
    lu_strip_fn strip;
    /* The same with U12 = L21^T, read from the rows j0.. of L21, on the lower triangle j <= i. */
    lu_strip_fn strip_lower;
    /* Step j of the panel [j0, je); returns the next pivot row. */
    int (*eliminate)(const struct lu_ctx *c, int j, int j0, int je);
    /* trsm on a triangle of at most PANEL rows. */
    void (*trsm_small)(double *const *a, int k0, int k1, int j0, int j1);
    /* max |a[i][j]|, or FBF_E_NOT_FINITE; scan_lower: the same over the lower triangle j <= i. */
    fbf_status (*scan)(double *const *a, int n, double *amax);
    fbf_status (*scan_lower)(double *const *a, int n, double *amax);
    /* The multi-vector dot products and axpys of the Cholesky solves (see solver.h). */
    void (*dots)(const double *const *r, int nr, double *const *x, int j0, int j1, int g,
                 double *acc);
    void (*axpys)(const double *const *r, int nr, double *const *x, int j0, int j1, int g,
                  const double *y);
    int nr;         /* columns per strip */
    int solve_rows; /* rows per tile of dots and axpys */
} lu_ops;

/* State of one factorization. */
typedef struct lu_ctx {
    double *const *a; /* rows a[1..n] */
    int n;
    int *indx;
    double sign; /* sign of the permutation so far */
    const lu_ops *ops;
} lu_ctx;

static int min_int(int x, int y) { return x < y ? x : y; }
static int max_int(int x, int y) { return x > y ? x : y; }

/* ---------------------------------------------------------------------------------------------
 * Bodies of the per-instruction-set operations. They are inlined into each version, where mr,
 * nr and fused are constants.
 */

/* The register tile: c[r][j] -= sum_{k < kc} ar[r][k] * b[k*nr + j] for r < mr, j < nr.
 * ar: mr row pointers into L21, b: the packed kc x nr strip of U12, cr: mr row pointers into A22.
 * The r and j loops unroll completely, so acc stays in registers; fused uses fma(). */
static LU_INLINE void tile_body(int kc, const double *const *ar, const double *restrict b,
                                double *const *cr, int mr, int nr, int fused)
{
    double acc[MR_MAX][NR_MAX];
    int r, j, k;

    FBF__UNROLL
    for (r = 0; r < mr; r++)
        for (j = 0; j < nr; j++) acc[r][j] = 0.0;
    for (k = 0; k < kc; k++) {
        const double *restrict bk = b + (size_t)k * (size_t)nr;
        FBF__UNROLL
        for (r = 0; r < mr; r++) {
            const double x = ar[r][k];
            for (j = 0; j < nr; j++)
                acc[r][j] = fused ? fma(x, bk[j], acc[r][j]) : acc[r][j] + x * bk[j];
        }
    }
    FBF__UNROLL
    for (r = 0; r < mr; r++) {
        double *c = cr[r];
        for (j = 0; j < nr; j++) c[j] -= acc[r][j];
    }
}

/* b[k*nr + j] = a[k0+k][j0+j] for k < kc, j < nc; zero for nc <= j < nr. */
static LU_INLINE void pack_body(double *const *a, int k0, int kc, int j0, int nc, int nr,
                                double *restrict b)
{
    int k;
    for (k = 0; k < kc; k++) {
        double *dst = b + (size_t)k * (size_t)nr;
        if (nc == nr) {
            memcpy(dst, a[k0 + k] + j0, (size_t)nr * sizeof *dst);
        } else {
            memcpy(dst, a[k0 + k] + j0, (size_t)nc * sizeof *dst);
            memset(dst + nc, 0, (size_t)(nr - nc) * sizeof *dst);
        }
    }
}

/* The transposed strip: b[k*nr + j] = a[j0+j][k0+k] for k < kc, j < nc; zero for j >= nc. */
static LU_INLINE void pack_t_body(double *const *a, int k0, int kc, int j0, int nc, int nr,
                                  double *restrict b)
{
    int k, j;
    for (j = 0; j < nr; j++) {
        const double *src = j < nc ? a[j0 + j] + k0 : zeros;
        for (k = 0; k < kc; k++) b[(size_t)k * (size_t)nr + (size_t)j] = src[k];
    }
}

/* Bytes of row i of an edge tile at the columns [j0, j0+nc), d = i - j0: all nc columns, or when
 * lower only those j <= i. */
static LU_INLINE size_t edge_bytes(int nc, int d, int lower)
{
    return (size_t)(lower ? min_int(nc, d + 1) : nc) * sizeof(double);
}

/* A tile at the edge of A22 (fewer than mr rows or nr columns, or, when lower, crossing the
 * diagonal) through a scratch tile. When lower, row i+r reads and writes only the columns
 * j <= i+r (the rows of a lower strip start at j0, so at least one). */
static LU_INLINE void edge_tile_body(double *const *a, int i, int rows, int j0, int nc, int kc,
                                     const double *const *ar, const double *b, int mr, int nr,
                                     int fused, int lower)
{
    double tile[MR_MAX][NR_MAX];
    double *cr[MR_MAX];
    int r;

    memset(tile, 0, sizeof tile);
    for (r = 0; r < mr; r++) cr[r] = tile[r];
    for (r = 0; r < rows; r++)
        memcpy(tile[r], a[i + r] + j0, edge_bytes(nc, i + r - j0, lower));
    tile_body(kc, ar, b, cr, mr, nr, fused);
    for (r = 0; r < rows; r++)
        memcpy(a[i + r] + j0, tile[r], edge_bytes(nc, i + r - j0, lower));
}

/* lu_ops.strip (lower = 0) and lu_ops.strip_lower (lower = 1): pack the strip of U12, then
 * sweep it down the rows in tiles of mr. When lower, U12 is packed from the rows [j0, j0+nc)
 * of L21 and the rows above j0 are skipped. */
static LU_INLINE void strip_body(const lu_ctx *c, int i0, int i1, int k0, int kc, int j0, int nc,
                                 int mr, int nr, int fused, int lower)
{
    double b[KC * NR_MAX];
    const double *ar[MR_MAX];
    double *cr[MR_MAX];
    double *const *a = c->a;
    int i, r;

    if (lower) {
        i0 = max_int(i0, j0);
        if (i0 >= i1) return;
        pack_t_body(a, k0, kc, j0, nc, nr, b);
    } else {
        pack_body(a, k0, kc, j0, nc, nr, b);
    }
    for (i = i0; i < i1; i += mr) {
        const int rows = min_int(mr, i1 - i);
        for (r = 0; r < mr; r++) {
            ar[r] = r < rows ? a[i + r] + k0 : zeros;
            cr[r] = r < rows ? a[i + r] + j0 : NULL;
        }
        if (rows == mr && nc == nr && (!lower || i >= j0 + nc - 1))
            tile_body(kc, ar, b, cr, mr, nr, fused);
        else
            edge_tile_body(a, i, rows, j0, nc, kc, ar, b, mr, nr, fused, lower);
    }
}

/* lu_ops.eliminate: column j of L (the rows below j divided by the pivot) and the rank-1 update
 * a[i][q] -= a[i][j] * a[j][q] of the panel columns q in (j, je). Returns the row of the largest
 * |a[i][j+1]| below row j, the next pivot, found on the way. A full-width panel runs a fixed-length
 * loop over all PANEL columns with the multipliers of the columns <= j set to 0, so that it
 * vectorises (x - l * 0 leaves x as it is; column j is stored afterwards). */
static LU_INLINE int eliminate_body(const lu_ctx *c, int j, int j0, int je)
{
    double *const *a = c->a;
    const double *u = a[j];
    const double piv = u[j];
    const double inv = 1.0 / piv;
    const int scale = fabs(piv) >= 1.0 / DBL_MAX; /* 1/piv is finite: multiply, else divide */
    const int full = je - j0 == PANEL;
    double um[PANEL];
    double best = -1.0;
    int i, q, p = j + 1;

    for (q = 0; q < PANEL; q++) um[q] = full && j0 + q > j ? u[j0 + q] : 0.0;
    for (i = j + 1; i <= c->n; i++) {
        double *restrict r = a[i];
        const double l = scale ? r[j] * inv : r[j] / piv;
        if (full)
            for (q = 0; q < PANEL; q++) r[j0 + q] -= l * um[q];
        else
            for (q = j + 1; q < je; q++) r[q] -= l * u[q];
        r[j] = l;
        if (j + 1 < je && fabs(r[j + 1]) > best) {
            best = fabs(r[j + 1]);
            p = i;
        }
    }
    return p;
}

/* lu_ops.trsm_small: rows [k0, k1) of the columns [j0, j1) become L11^-1 times themselves, where
 * L11 is the unit lower triangle a[k0..k1-1][k0..k1-1]:
 * a[i][j] -= sum_{k0 <= p < i} a[i][p] * a[p][j], i ascending; in strips of W columns. */
static LU_INLINE void trsm_small_body(double *const *a, int k0, int k1, int j0, int j1)
{
    enum { W = 16 };
    int i, p, j, jb;

    for (jb = j0; jb < j1; jb += W) {
        const int w = min_int(W, j1 - jb);
        for (i = k0 + 1; i < k1; i++) {
            double *restrict ri = a[i] + jb;
            for (p = k0; p < i; p++) {
                const double l = a[i][p];
                const double *restrict rp = a[p] + jb;
                if (w == W)
                    for (j = 0; j < W; j++) ri[j] -= l * rp[j];
                else
                    for (j = 0; j < w; j++) ri[j] -= l * rp[j];
            }
        }
    }
}

/* lu_ops.scan: max |a[i][j]| over the matrix (when lower, its lower triangle j <= i) into *amax,
 * FBF_E_NOT_FINITE for a NaN or an infinity. On IEEE doubles the bits of |x| (sign cleared) order
 * like |x| as unsigned integers, and NaN and infinity have the largest, so one integer max (which
 * vectorises) does both. */
static LU_INLINE fbf_status scan_body(double *const *a, int n, double *amax, int lower)
{
    enum { W = 8 };
    const uint64_t magnitude = 0x7FFFFFFFFFFFFFFFu, infinity = 0x7FF0000000000000u;
    uint64_t m[W] = {0, 0, 0, 0, 0, 0, 0, 0}, u;
    int i, j, t;

    for (i = 1; i <= n; i++) {
        const double *r = a[i];
        const int last = lower ? i : n;
        for (j = 1; j + W <= last + 1; j += W) {
            FBF__UNROLL
            for (t = 0; t < W; t++) {
                memcpy(&u, r + j + t, sizeof u);
                u &= magnitude;
                m[t] = u > m[t] ? u : m[t];
            }
        }
        for (; j <= last; j++) {
            memcpy(&u, r + j, sizeof u);
            u &= magnitude;
            m[0] = u > m[0] ? u : m[0];
        }
    }
    for (t = 1; t < W; t++) m[0] = m[t] > m[0] ? m[t] : m[0];
    if (m[0] >= infinity) return FBF_E_NOT_FINITE;
    memcpy(amax, &m[0], sizeof *amax);
    return FBF_OK;
}

/* The solve kernels (contract in solver.h) on a tile of NR rows r[0..NR-1] and G vectors, both
 * constants after inlining, so that the NR x G x 8 partial sums (or the G running x values) stay
 * in registers: each element of x is loaded once for all NR rows and each element of a row once
 * for all G vectors; in dots the NR x G partial sums are independent FMA chains that hide the
 * FMA latency, in axpys the elements of x are. The operations on one vector do not depend on G.
 * SOLVE_R_MAX: the most rows of any version's tile. */
enum { DOT_G = 3, SOLVE_R_MAX = 8, ACC_ROW = 8 * FBF__SOLVE_G };

static LU_INLINE void dots_tile(const double *const *r, int nr, double *const *x, int j0, int j1,
                                int g, double *acc, int fused)
{
    double s[SOLVE_R_MAX][DOT_G][8];
    const double *rq[SOLVE_R_MAX], *xv[DOT_G];
    int j, q, t, v;

    for (q = 0; q < nr; q++) {
        rq[q] = r[q];
        for (v = 0; v < g; v++) memcpy(s[q][v], acc + ACC_ROW * q + 8 * v, sizeof s[q][v]);
    }
    for (v = 0; v < g; v++) xv[v] = x[v];
    for (j = j0; j + 8 <= j1; j += 8) {
        FBF__UNROLL
        for (q = 0; q < nr; q++) {
            FBF__UNROLL
            for (v = 0; v < g; v++) {
                const double *a = rq[q] + j, *b = xv[v] + j;
                for (t = 0; t < 8; t++)
                    s[q][v][t] = fused ? fma(a[t], b[t], s[q][v][t]) : s[q][v][t] + a[t] * b[t];
            }
        }
    }
    for (; j < j1; j++)
        for (q = 0; q < nr; q++)
            for (v = 0; v < g; v++)
                s[q][v][0] = fused ? fma(rq[q][j], xv[v][j], s[q][v][0])
                                   : s[q][v][0] + rq[q][j] * xv[v][j];
    for (q = 0; q < nr; q++)
        for (v = 0; v < g; v++) memcpy(acc + ACC_ROW * q + 8 * v, s[q][v], sizeof s[q][v]);
}

/* x_v[j] -= y[q][v] * r_q[j] for q = nr-1 down to 0, v < g <= DOT_G, j in [j0, j1); the x_v
 * are distinct arrays (the ones past g unused), restrict so that the loop vectorises. */
static LU_INLINE void axpys_part(const double *const *r, int nr, int j0, int j1, int g,
                                 const double *y, double *restrict x0, double *restrict x1,
                                 double *restrict x2, int fused)
{
    const double *rq[SOLVE_R_MAX];
    int j, q;

    for (q = 0; q < nr; q++) rq[q] = r[q];
    for (j = j0; j < j1; j++) {
        double a0 = x0[j], a1 = g > 1 ? x1[j] : 0.0, a2 = g > 2 ? x2[j] : 0.0;
        FBF__UNROLL
        for (q = nr - 1; q >= 0; q--) {
            const double *c = y + FBF__SOLVE_G * q;
            const double e = rq[q][j];
            a0 = fused ? fma(-c[0], e, a0) : a0 - c[0] * e;
            if (g > 1) a1 = fused ? fma(-c[1], e, a1) : a1 - c[1] * e;
            if (g > 2) a2 = fused ? fma(-c[2], e, a2) : a2 - c[2] * e;
        }
        x0[j] = a0;
        if (g > 1) x1[j] = a1;
        if (g > 2) x2[j] = a2;
    }
}

/* axpys_part in blocks of 8 (constant trip counts: they vectorise), then the rest. */
static LU_INLINE void axpys_tile(const double *const *r, int nr, double *const *x, int j0,
                                 int j1, int g, const double *y, int fused)
{
    double *x1 = g > 1 ? x[1] : NULL, *x2 = g > 2 ? x[2] : NULL;
    int j;
    for (j = j0; j + 8 <= j1; j += 8) axpys_part(r, nr, j, j + 8, g, y, x[0], x1, x2, fused);
    axpys_part(r, nr, j, j1, g, y, x[0], x1, x2, fused);
}

/* lu_ops.dots and lu_ops.axpys for any nr and g: one tile of R rows (the version's tile height)
 * when nr == R, else single rows; groups of DOT_G vectors; each call with its sizes constant. */
#define SOLVE_SWITCH(tile, R, nr, g, r, x, j0, j1, extra, fused)                                \
    do {                                                                                       \
        if ((nr) == (R)) {                                                                     \
            switch (g) {                                                                       \
            case 3: tile(r, R, x, j0, j1, 3, extra, fused); break;                             \
            case 2: tile(r, R, x, j0, j1, 2, extra, fused); break;                             \
            default: tile(r, R, x, j0, j1, 1, extra, fused); break;                            \
            }                                                                                  \
        } else {                                                                               \
            switch (g) {                                                                       \
            case 3: tile(r, 1, x, j0, j1, 3, extra, fused); break;                             \
            case 2: tile(r, 1, x, j0, j1, 2, extra, fused); break;                             \
            default: tile(r, 1, x, j0, j1, 1, extra, fused); break;                            \
            }                                                                                  \
        }                                                                                      \
    } while (0)

static LU_INLINE void dots_body(const double *const *r0, int nr, double *const *x0, int j0,
                                int j1, int g, double *acc0, int fused, int R)
{
    int q, v;
    for (q = 0; q < nr; q += (nr == R ? R : 1))
        for (v = 0; v < g; v += DOT_G)
            SOLVE_SWITCH(dots_tile, R, nr, min_int(g - v, DOT_G), r0 + q, x0 + v, j0, j1,
                         acc0 + ACC_ROW * q + 8 * v, fused);
}

static LU_INLINE void axpys_body(const double *const *r0, int nr, double *const *x0, int j0,
                                 int j1, int g, const double *y0, int fused, int R)
{
    int q, v;
    /* descending rows: with single rows (nr != R) the last row goes first, as inside a tile */
    for (q = nr == R ? 0 : nr - 1; q >= 0; q -= (nr == R ? R : 1))
        for (v = 0; v < g; v += DOT_G)
            SOLVE_SWITCH(axpys_tile, R, nr, min_int(g - v, DOT_G), r0 + q, x0 + v, j0, j1,
                         y0 + FBF__SOLVE_G * q + v, fused);
}

/* One version of lu_ops: target attribute, register tile mr x nr of the updates, sr rows per
 * tile of the solve kernels (at most SOLVE_R_MAX, checked below), fma or not. */
#define LU_VERSION(name, target, mr, nr, sr, fused)                                              \
    target static void strip_##name(const lu_ctx *c, int i0, int i1, int k0, int kc, int j0,     \
                                    int nc)                                                      \
    {                                                                                            \
        strip_body(c, i0, i1, k0, kc, j0, nc, mr, nr, fused, 0);                                 \
    }                                                                                            \
    target static void strip_lower_##name(const lu_ctx *c, int i0, int i1, int k0, int kc,       \
                                          int j0, int nc)                                        \
    {                                                                                            \
        strip_body(c, i0, i1, k0, kc, j0, nc, mr, nr, fused, 1);                                 \
    }                                                                                            \
    target static int eliminate_##name(const lu_ctx *c, int j, int j0, int je)                   \
    {                                                                                            \
        return eliminate_body(c, j, j0, je);                                                     \
    }                                                                                            \
    target static void trsm_small_##name(double *const *a, int k0, int k1, int j0, int j1)       \
    {                                                                                            \
        trsm_small_body(a, k0, k1, j0, j1);                                                      \
    }                                                                                            \
    target static fbf_status scan_##name(double *const *a, int n, double *amax)                  \
    {                                                                                            \
        return scan_body(a, n, amax, 0);                                                         \
    }                                                                                            \
    target static fbf_status scan_lower_##name(double *const *a, int n, double *amax)            \
    {                                                                                            \
        return scan_body(a, n, amax, 1);                                                         \
    }                                                                                            \
    target static void dots_##name(const double *const *r, int n_r, double *const *x, int j0,   \
                                   int j1, int g, double *acc)                                   \
    {                                                                                            \
        dots_body(r, n_r, x, j0, j1, g, acc, fused, sr);                                         \
    }                                                                                            \
    target static void axpys_##name(const double *const *r, int n_r, double *const *x, int j0,  \
                                    int j1, int g, const double *y)                              \
    {                                                                                            \
        axpys_body(r, n_r, x, j0, j1, g, y, fused, sr);                                          \
    }                                                                                            \
    typedef char solve_rows_fit_##name[(sr) >= 1 && (sr) <= SOLVE_R_MAX ? 1 : -1];              \
    static const lu_ops ops_##name = {strip_##name,      strip_lower_##name, eliminate_##name,   \
                                      trsm_small_##name, scan_##name,        scan_lower_##name,  \
                                      dots_##name,       axpys_##name,       nr, sr};

#ifdef FP_FAST_FMA /* fma() is a single instruction (e.g. AArch64): use it in the baseline too */
#define LU_BASE_FUSED 1
#else
#define LU_BASE_FUSED 0
#endif
#define LU_NO_TARGET
LU_VERSION(base, LU_NO_TARGET, 8, 4, 1, LU_BASE_FUSED)
#ifdef LU_X86_DISPATCH
LU_VERSION(avx2, __attribute__((target("avx2,fma"))), 6, 8, 2, 1)
LU_VERSION(avx512, __attribute__((target("avx512f,fma"))), 8, 16, 8, 1)
#endif

/* The version for `version` (see fbf__lu_decompose_version), NULL when unavailable. */
static const lu_ops *pick_ops(int version)
{
#ifdef LU_X86_DISPATCH
    int fma, avx512, avx2;
    __builtin_cpu_init(); /* needed only before constructors have run; cheap */
    fma = __builtin_cpu_supports("fma");
    avx512 = fma && __builtin_cpu_supports("avx512f");
    avx2 = fma && __builtin_cpu_supports("avx2");
    if (version == 0) version = avx512 ? 3 : avx2 ? 2 : 1;
    if (version == 3) return avx512 ? &ops_avx512 : NULL;
    if (version == 2) return avx2 ? &ops_avx2 : NULL;
#endif
    return version == 0 || version == 1 ? &ops_base : NULL;
}

/* ---------------------------------------------------------------------------------------------
 * The blocked operations.
 */

/* Split w columns (or rows) in two, the first part a multiple of PANEL when possible. */
static int split(int w)
{
    int h = w / 2;
    return h >= PANEL ? h - h % PANEL : h;
}

/* The blocks of an update, each done by strip (lu_ops.strip or strip_lower). */
static void sweep(const lu_ctx *c, lu_strip_fn strip, int i0, int i1, int j0, int j1, int k0,
                  int k1)
{
    const int nr = c->ops->nr;
    int kb, ib, jb;

    for (kb = k0; kb < k1; kb += KC) {
        const int kc = min_int(KC, k1 - kb);
        for (ib = i0; ib < i1; ib += MC) {
            const int ie = min_int(ib + MC, i1);
            for (jb = j0; jb < j1; jb += nr) strip(c, ib, ie, kb, kc, jb, min_int(nr, j1 - jb));
        }
    }
}

/* a[i][j] -= sum_{k0 <= k < k1} a[i][k] * a[k][j] for i in [i0, i1), j in [j0, j1). The column
 * range [k0, k1) lies left of [j0, j1) and the row range [k0, k1) above [i0, i1). */
static void update(const lu_ctx *c, int i0, int i1, int j0, int j1, int k0, int k1)
{
    sweep(c, c->ops->strip, i0, i1, j0, j1, k0, k1);
}

/* Rows [k0, k1) of the columns [j0, j1) times L11^-1 (see trsm_small_body), recursively so that
 * most of the work is update(). */
static void trsm(const lu_ctx *c, int k0, int k1, int j0, int j1)
{
    int km, jb;
    if (j1 - j0 > TRSM_NC) { /* blocks of columns, each small enough to stay in cache */
        for (jb = j0; jb < j1; jb += TRSM_NC) trsm(c, k0, k1, jb, min_int(jb + TRSM_NC, j1));
        return;
    }
    if (k1 - k0 <= PANEL) {
        c->ops->trsm_small(c->a, k0, k1, j0, j1);
        return;
    }
    km = k0 + split(k1 - k0);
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
        p = c->ops->eliminate(c, j, j0, j0 + w);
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
    j1 = j0 + split(w);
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
    c.ops = pick_ops(version);
    if (!c.ops) return FBF_E_UNSUPPORTED;
    if (d) *d = 1.0;
    s = c.ops->scan(a, n, &amax);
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

/* The kernels shared with src/cholesky.c (solver.h). */
const fbf__dense_kernels *fbf__dense_kernels_pick(int version) { return pick_ops(version); }

void fbf__dense_update_lower(const fbf__dense_kernels *k, double *const *a, int i0, int i1,
                             int j0, int j1, int k0, int k1)
{
    lu_ctx c;
    c.a = a;
    c.n = 0;
    c.indx = NULL;
    c.sign = 1.0;
    c.ops = k;
    sweep(&c, k->strip_lower, i0, i1, j0, j1, k0, k1);
}

fbf_status fbf__dense_scan_lower(const fbf__dense_kernels *k, double *const *a, int n,
                                 double *amax)
{
    return k->scan_lower(a, n, amax);
}

int fbf__dense_solve_rows(const fbf__dense_kernels *k) { return k->solve_rows; }

void fbf__dense_dots(const fbf__dense_kernels *k, const double *const *r, int nr,
                     double *const *x, int j0, int j1, int g, double *acc)
{
    k->dots(r, nr, x, j0, j1, g, acc);
}

void fbf__dense_axpys(const fbf__dense_kernels *k, const double *const *r, int nr,
                      double *const *x, int j0, int j1, int g, const double *y)
{
    k->axpys(r, nr, x, j0, j1, g, y);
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
    shift = (15 - ((uintptr_t)block / sizeof(double)) % 8) % 8; /* (block + shift + 1) aligned */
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
