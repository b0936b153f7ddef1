/*
 * The dense kernels (contract in dense_kernels.h): the register-tiled update A22 -= L21 U12 of
 * the paper's LU (src/lu.c) and, with U12 = L21^T on the lower triangle, of the Cholesky
 * (src/cholesky.c); the LU's panel step and small triangular solve; the scans for NaN and
 * infinity; the multi-vector dot products and axpys of the Cholesky solves.
 *
 * Almost all flops of a factorization are in the update: it copies a KC x NR strip of U12 into a
 * buffer on the stack (L1-resident) and multiplies MR rows of L21 at a time into an MR x NR tile
 * of A22 held in registers. The hot loops are plain C with constant trip counts, which GCC
 * vectorises at -O2. On x86 with GCC or Clang they are compiled three times (AVX-512, AVX2+FMA,
 * baseline SSE2) and the version the CPU supports is chosen at run time; -DFBF_LU_NO_DISPATCH
 * keeps only the baseline. Nothing is allocated.
 */
#include "dense_kernels.h"

#include "common.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * Compiler helpers (all optional: without them the code is plain C99 and still correct).
 */
#if defined(__GNUC__)
#define DK_INLINE __attribute__((always_inline)) inline
#else
#define DK_INLINE inline
#endif

#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__)) && \
    !defined(FBF_LU_NO_DISPATCH)
#define X86_DISPATCH 1
#endif

/* Tuning (chosen by timing; the machine and the size: CHANGELOG.md). MR_MAX x NR_MAX: the
 * largest register tile of any version. KC: depth of one packed strip (KC*NR doubles, 32 KB for
 * NR = 16: L1). MC: rows of L21 swept per packed strip (MC*KC doubles, 512 KB: L2). PANEL: width
 * of the column-by-column panels and of the triangles solved directly.
 * The stack holds at most one strip and two tiles (about 34 KB). */
enum { MR_MAX = 8, NR_MAX = 16, KC = 256, MC = 256, PANEL = FBF__DENSE_PANEL };

static const double zeros[KC] = {0.0}; /* the rows of L21 past its end, for a partial tile */

typedef void (*strip_fn)(double *const *a, int i0, int i1, int k0, int kc, int j0, int nc);

/* The operations compiled once per instruction set (see DK_VERSION below); the struct is the
 * opaque fbf__dense_kernels of dense_kernels.h. */
struct fbf__dense_kernels {
    /* A22 -= L21 U12 for rows [i0, i1), columns [j0, j0+nc) (nc <= nr), depth [k0, k0+kc). */
    strip_fn strip;
    /* The same with U12 = L21^T, read from the rows j0.. of L21, on the lower triangle j <= i. */
    strip_fn strip_lower;
    /* Step j of the panel [j0, je); returns the next pivot row. */
    int (*eliminate)(double *const *a, int n, int j, int j0, int je);
    /* trsm on a triangle of at most PANEL rows. */
    void (*trsm_small)(double *const *a, int k0, int k1, int j0, int j1);
    /* max |a[i][j]|, or FBF_E_NOT_FINITE; scan_lower: the same over the lower triangle j <= i. */
    fbf_status (*scan)(double *const *a, int n, double *amax);
    fbf_status (*scan_lower)(double *const *a, int n, double *amax);
    /* The multi-vector dot products and axpys of the Cholesky solves (see dense_kernels.h). */
    void (*dots)(const double *const *r, int nr, double *const *x, int j0, int j1, int g,
                 double *acc);
    void (*axpys)(const double *const *r, int nr, double *const *x, int j0, int j1, int g,
                  const double *y);
    int nr;         /* columns per strip */
    int solve_rows; /* rows per tile of dots and axpys */
};

static int min_int(int x, int y) { return x < y ? x : y; }
static int max_int(int x, int y) { return x > y ? x : y; }

/* ---------------------------------------------------------------------------------------------
 * Bodies of the per-instruction-set operations. They are inlined into each version, where mr,
 * nr and fused are constants.
 */

/* The register tile: c[r][j] -= sum_{k < kc} ar[r][k] * b[k*nr + j] for r < mr, j < nr.
 * ar: mr row pointers into L21, b: the packed kc x nr strip of U12, cr: mr row pointers into A22.
 * The r and j loops unroll completely, so acc stays in registers; fused uses fma(). */
static DK_INLINE void tile_body(int kc, const double *const *ar, const double *restrict b,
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
static DK_INLINE void pack_body(double *const *a, int k0, int kc, int j0, int nc, int nr,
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
static DK_INLINE void pack_t_body(double *const *a, int k0, int kc, int j0, int nc, int nr,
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
static DK_INLINE size_t edge_bytes(int nc, int d, int lower)
{
    return (size_t)(lower ? min_int(nc, d + 1) : nc) * sizeof(double);
}

/* A tile at the edge of A22 (fewer than mr rows or nr columns, or, when lower, crossing the
 * diagonal) through a scratch tile. When lower, row i+r reads and writes only the columns
 * j <= i+r (the rows of a lower strip start at j0, so at least one). */
static DK_INLINE void edge_tile_body(double *const *a, int i, int rows, int j0, int nc, int kc,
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

/* strip (lower = 0) and strip_lower (lower = 1) of the kernels: pack the strip of U12, then
 * sweep it down the rows in tiles of mr. When lower, U12 is packed from the rows [j0, j0+nc)
 * of L21 and the rows above j0 are skipped. */
static DK_INLINE void strip_body(double *const *a, int i0, int i1, int k0, int kc, int j0, int nc,
                                 int mr, int nr, int fused, int lower)
{
    double b[KC * NR_MAX];
    const double *ar[MR_MAX];
    double *cr[MR_MAX];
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

/* eliminate: column j of L (the rows below j divided by the pivot) and the rank-1 update
 * a[i][q] -= a[i][j] * a[j][q] of the panel columns q in (j, je). Returns the row of the largest
 * |a[i][j+1]| below row j, the next pivot, found on the way. A full-width panel runs a fixed-length
 * loop over all PANEL columns with the multipliers of the columns <= j set to 0, so that it
 * vectorises (x - l * 0 leaves x as it is; column j is stored afterwards). */
static DK_INLINE int eliminate_body(double *const *a, int n, int j, int j0, int je)
{
    const double *u = a[j];
    const double piv = u[j];
    const double inv = 1.0 / piv;
    const int scale = fabs(piv) >= 1.0 / DBL_MAX; /* 1/piv is finite: multiply, else divide */
    const int full = je - j0 == PANEL;
    double um[PANEL];
    double best = -1.0;
    int i, q, p = j + 1;

    for (q = 0; q < PANEL; q++) um[q] = full && j0 + q > j ? u[j0 + q] : 0.0;
    for (i = j + 1; i <= n; i++) {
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

/* trsm_small: rows [k0, k1) of the columns [j0, j1) become L11^-1 times themselves, where
 * L11 is the unit lower triangle a[k0..k1-1][k0..k1-1]:
 * a[i][j] -= sum_{k0 <= p < i} a[i][p] * a[p][j], i ascending; in strips of W columns. */
static DK_INLINE void trsm_small_body(double *const *a, int k0, int k1, int j0, int j1)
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

/* scan: max |a[i][j]| over the matrix (when lower, its lower triangle j <= i) into *amax,
 * FBF_E_NOT_FINITE for a NaN or an infinity. On IEEE doubles the bits of |x| (sign cleared) order
 * like |x| as unsigned integers, and NaN and infinity have the largest, so one integer max (which
 * vectorises) does both. */
static DK_INLINE fbf_status scan_body(double *const *a, int n, double *amax, int lower)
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

/* The solve kernels (dense_kernels.h) on a tile of NR rows r[0..NR-1] and G vectors, both
 * constants after inlining, so that the NR x G x 8 partial sums (or the G running x values) stay
 * in registers: each element of x is loaded once for all NR rows and each element of a row once
 * for all G vectors; in dots the NR x G partial sums are independent FMA chains that hide the
 * FMA latency, in axpys the elements of x are. The operations on one vector do not depend on G.
 * SOLVE_R_MAX: the most rows of any version's tile. */
enum { DOT_G = 3, SOLVE_R_MAX = 8, ACC_ROW = 8 * FBF__SOLVE_G };

static DK_INLINE void dots_tile(const double *const *r, int nr, double *const *x, int j0, int j1,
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
static DK_INLINE void axpys_part(const double *const *r, int nr, int j0, int j1, int g,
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
static DK_INLINE void axpys_tile(const double *const *r, int nr, double *const *x, int j0,
                                 int j1, int g, const double *y, int fused)
{
    double *x1 = g > 1 ? x[1] : NULL, *x2 = g > 2 ? x[2] : NULL;
    int j;
    for (j = j0; j + 8 <= j1; j += 8) axpys_part(r, nr, j, j + 8, g, y, x[0], x1, x2, fused);
    axpys_part(r, nr, j, j1, g, y, x[0], x1, x2, fused);
}

/* dots and axpys for any nr and g: one tile of R rows (the version's tile height)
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

static DK_INLINE void dots_body(const double *const *r0, int nr, double *const *x0, int j0,
                                int j1, int g, double *acc0, int fused, int R)
{
    int q, v;
    for (q = 0; q < nr; q += (nr == R ? R : 1))
        for (v = 0; v < g; v += DOT_G)
            SOLVE_SWITCH(dots_tile, R, nr, min_int(g - v, DOT_G), r0 + q, x0 + v, j0, j1,
                         acc0 + ACC_ROW * q + 8 * v, fused);
}

static DK_INLINE void axpys_body(const double *const *r0, int nr, double *const *x0, int j0,
                                 int j1, int g, const double *y0, int fused, int R)
{
    int q, v;
    /* descending rows: with single rows (nr != R) the last row goes first, as inside a tile */
    for (q = nr == R ? 0 : nr - 1; q >= 0; q -= (nr == R ? R : 1))
        for (v = 0; v < g; v += DOT_G)
            SOLVE_SWITCH(axpys_tile, R, nr, min_int(g - v, DOT_G), r0 + q, x0 + v, j0, j1,
                         y0 + FBF__SOLVE_G * q + v, fused);
}

/* One version of the kernels: target attribute, register tile mr x nr of the updates, sr rows per
 * tile of the solve kernels (at most SOLVE_R_MAX, checked below), fma or not. */
#define DK_VERSION(name, target, mr, nr, sr, fused)                                              \
    target static void strip_##name(double *const *a, int i0, int i1, int k0, int kc, int j0,    \
                                    int nc)                                                      \
    {                                                                                            \
        strip_body(a, i0, i1, k0, kc, j0, nc, mr, nr, fused, 0);                                 \
    }                                                                                            \
    target static void strip_lower_##name(double *const *a, int i0, int i1, int k0, int kc,      \
                                          int j0, int nc)                                        \
    {                                                                                            \
        strip_body(a, i0, i1, k0, kc, j0, nc, mr, nr, fused, 1);                                 \
    }                                                                                            \
    target static int eliminate_##name(double *const *a, int n, int j, int j0, int je)           \
    {                                                                                            \
        return eliminate_body(a, n, j, j0, je);                                                  \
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
    static const fbf__dense_kernels ops_##name = {                                              \
        strip_##name, strip_lower_##name, eliminate_##name, trsm_small_##name, scan_##name,      \
        scan_lower_##name, dots_##name, axpys_##name, nr, sr};

#ifdef FP_FAST_FMA /* fma() is a single instruction (e.g. AArch64): use it in the baseline too */
#define BASE_FUSED 1
#else
#define BASE_FUSED 0
#endif
#define NO_TARGET
DK_VERSION(base, NO_TARGET, 8, 4, 1, BASE_FUSED)
#ifdef X86_DISPATCH
DK_VERSION(avx2, __attribute__((target("avx2,fma"))), 6, 8, 2, 1)
DK_VERSION(avx512, __attribute__((target("avx512f,fma"))), 8, 16, 8, 1)
#endif

/* The kernels of `version` (dense_kernels.h), NULL when unavailable. */
static const fbf__dense_kernels *pick_ops(int version)
{
#ifdef X86_DISPATCH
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

/* The blocks of an update, each done by strip (the kernels' strip or strip_lower). */
static void sweep(const fbf__dense_kernels *k, strip_fn strip, double *const *a, int i0, int i1,
                  int j0, int j1, int k0, int k1)
{
    const int nr = k->nr;
    int kb, ib, jb;

    for (kb = k0; kb < k1; kb += KC) {
        const int kc = min_int(KC, k1 - kb);
        for (ib = i0; ib < i1; ib += MC) {
            const int ie = min_int(ib + MC, i1);
            for (jb = j0; jb < j1; jb += nr) strip(a, ib, ie, kb, kc, jb, min_int(nr, j1 - jb));
        }
    }
}

/* ---------------------------------------------------------------------------------------------
 * Entry points (dense_kernels.h).
 */

const fbf__dense_kernels *fbf__dense_kernels_pick(int version) { return pick_ops(version); }

int fbf__dense_split(int w)
{
    int h = w / 2;
    return h >= PANEL ? h - h % PANEL : h;
}

void fbf__dense_update(const fbf__dense_kernels *k, double *const *a, int i0, int i1, int j0,
                       int j1, int k0, int k1)
{
    sweep(k, k->strip, a, i0, i1, j0, j1, k0, k1);
}

void fbf__dense_update_lower(const fbf__dense_kernels *k, double *const *a, int i0, int i1,
                             int j0, int j1, int k0, int k1)
{
    sweep(k, k->strip_lower, a, i0, i1, j0, j1, k0, k1);
}

void fbf__dense_trsm_small(const fbf__dense_kernels *k, double *const *a, int k0, int k1, int j0,
                           int j1)
{
    k->trsm_small(a, k0, k1, j0, j1);
}

int fbf__dense_eliminate(const fbf__dense_kernels *k, double *const *a, int n, int j, int j0,
                         int je)
{
    return k->eliminate(a, n, j, j0, je);
}

fbf_status fbf__dense_scan(const fbf__dense_kernels *k, double *const *a, int n, double *amax)
{
    return k->scan(a, n, amax);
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
