/* Conjugate gradients on the stiffness blocks of the current shape, preconditioned by the
 * factor of an older one (krylov.h). The matrix is K_d of Eq. 6-7 with its boundary conditions,
 * symmetric positive definite like the factored one; it is kept as the upper triangle by columns
 * (column j: rows 1..j), every entry when every pair has a fiber, the nonzeros otherwise. Up to
 * KRYLOV_BATCH right-hand sides iterate together: one pass over the matrix and one solve pair
 * with the factor per iteration serve them all. */
#include "krylov.h"

#include "assembly.h"
#include "cholesky.h"
#include "common.h"
#include "timer.h"

#include <math.h>
#include <string.h>

enum { KRYLOV_BATCH = 8 };

typedef struct fbf__krylov {
    double **L[3];  /* every pair has a fiber: the lower triangle of each distinct K_d */
    fbf__csc K[3];  /* else: its upper triangle by columns, 0-based rows, the nonzeros */
    int dense;      /* L, not K */
    int vertices;   /* N of the vectors below */
    double *block;  /* the allocation behind r, z, p, q */
    double *r[KRYLOV_BATCH], *z[KRYLOV_BATCH], *p[KRYLOV_BATCH], *q[KRYLOV_BATCH];
} fbf__krylov;

/* The CG vectors, element 1 of each 64-byte aligned (as the factor's rows: the dense kernels
 * run faster on aligned vectors). */
static fbf_status vectors(fbf__system *s, fbf__krylov *kr)
{
    const size_t stride = ((size_t)s->p->NVertex + 1 + 7) / 8 * 8;
    double *base;
    int k;
    if (kr->block && kr->vertices == s->p->NVertex) return FBF_OK;
    fbf__free(&s->allocator, kr->block);
    if (!(kr->block = fbf__calloc(&s->allocator, 4 * KRYLOV_BATCH * stride + 8, sizeof(double))))
        return FBF_E_NOMEM;
    kr->vertices = s->p->NVertex;
    base = kr->block + fbf__align64_shift(kr->block);
    for (k = 0; k < KRYLOV_BATCH; k++) {
        kr->r[k] = base + (4 * k + 0) * stride;
        kr->z[k] = base + (4 * k + 1) * stride;
        kr->p[k] = base + (4 * k + 2) * stride;
        kr->q[k] = base + (4 * k + 3) * stride;
    }
    return FBF_OK;
}

/* The boundary conditions of fbf__system_block_column on a lower triangle without them:
 * ELIMINATE makes a fixed unknown's row and column those of the identity, PENALTY its diagonal
 * the fixed stiffness. */
static void lower_boundary(fbf__system *s, int d, double *const *L)
{
    const int N = s->p->NVertex;
    int *fixed = s->fixed + d * N; /* fixed[i], 1-based */
    int i, j;
    for (i = 1; i <= N; i++) {
        if (fixed[i]) {
            if (s->bc == FBF_BC_ELIMINATE) memset(L[i] + 1, 0, (size_t)(i - 1) * sizeof(double));
            L[i][i] = s->bc == FBF_BC_ELIMINATE ? 1.0 : s->p->FixedDiagonal;
            continue;
        }
        for (j = 1; j < i && s->bc == FBF_BC_ELIMINATE; j++) /* the fixed columns */
            if (fixed[j]) L[i][j] = 0.0;
    }
}

/* K_d, row by row (fbf__system_block_column, by symmetry: its boundary conditions included):
 * the lower triangle, or the nonzeros of the upper one by columns. */
static fbf_status assemble_block(fbf__system *s, fbf__krylov *kr, int d)
{
    const size_t N = (size_t)s->p->NVertex;
    fbf__csc *c = &kr->K[d];
    size_t nz = 0;
    fbf_status st;
    int j;
    if (kr->dense && !kr->L[d] && !(kr->L[d] = fbf__lower_alloc((int)N, &s->allocator)))
        return FBF_E_NOMEM;
    if (!kr->dense &&
        (st = fbf__csc_reserve(c, &s->allocator, N * (N + 1) / 2, s->p->NVertex)) != FBF_OK)
        return st;
    if (kr->dense && fbf__plain_fibers(s->p)) { /* each weight once */
        if ((st = fbf__lower_rows_plain(s->p, d, kr->L[d], s->row)) != FBF_OK) return st;
        lower_boundary(s, d, kr->L[d]);
        return FBF_OK;
    }
    for (j = 1; j <= (int)N; j++) {
        if ((st = fbf__system_block_column(s, d, j)) != FBF_OK) return st;
        if (kr->dense) {
            memcpy(kr->L[d][j] + 1, s->row + 1, (size_t)j * sizeof(double));
            continue;
        }
        c->colptr[j - 1] = (int)nz;
        fbf__csc_append(c, s->row, &nz, 1, j, j, 0);
    }
    if (!kr->dense) c->colptr[N] = (int)nz;
    return FBF_OK;
}

fbf_status fbf__krylov_assemble(fbf__system *s)
{
    fbf__krylov *kr = s->krylov;
    fbf_status st = FBF_OK;
    double t0 = fbf__seconds();
    int d;
    if (!kr && !(kr = s->krylov = fbf__calloc(&s->allocator, 1, sizeof *kr))) return FBF_E_NOMEM;
    /* with the dense factor the matrix takes no more room stored whole (and its products run
     * on the solves' kernels); else its nonzeros */
    kr->dense = s->solver->dense || (!s->p->Kept && !(s->p->FiberCutoff > 0.0));
    for (d = 0; d < s->distinct && st == FBF_OK; d++) st = assemble_block(s, kr, d);
    if (st == FBF_OK) st = vectors(s, kr);
    s->timings->assembly += fbf__seconds() - t0;
    return st;
}

/* y[k] = K x[k] for k < m, K symmetric from its upper triangle c (the sparse case). */
static void multiply_sparse(const fbf__csc *c, int N, double *const *x, double *const *y, int m)
{
    int j, k, e;
    for (k = 0; k < m; k++) memset(y[k] + 1, 0, (size_t)N * sizeof(double));
    for (j = 1; j <= N; j++)
        for (k = 0; k < m; k++) {
            const double *restrict xk = x[k];
            double *restrict yk = y[k];
            double acc = 0.0;
            for (e = c->colptr[j - 1]; e < c->colptr[j]; e++) {
                const int i = c->rowind[e] + 1;
                const double v = c->values[e];
                if (i == j) {
                    acc += v * xk[j];
                    continue;
                }
                yk[i] += v * xk[j];
                acc += v * xk[i];
            }
            yk[j] += acc;
        }
}

static void multiply(const fbf__krylov *kr, int d, int N, double *const *x, double *const *y,
                     int m)
{
    if (kr->dense) fbf__lower_multiply(kr->L[d], N, x, y, m);
    else multiply_sparse(&kr->K[d], N, x, y, m);
}

static double dot(const double *x, const double *y, int N) { return fbf__dot(x, y, 1, N + 1); }

/* The g <= KRYLOV_BATCH vectors x[k] (right-hand sides in, solutions out) by CG on block d of
 * the matrix, preconditioned by block pd of the factor. */
/* The start of CG: x[k] = guess[k] (or 0), r = b - K x, z = M^-1 r, p = z. ref[k] measures the
 * right-hand side, b^T M^-1 b, or x^T K x of a guess when larger (about b^T K^-1 b). */
static fbf_status start(fbf__system *s, int d, int pd, double *const *x, const double *const *guess,
                        int g, double *rz, double *ref)
{
    fbf__krylov *kr = s->krylov;
    const size_t bytes = (size_t)s->p->NVertex * sizeof(double);
    double *gx[KRYLOV_BATCH], *gq[KRYLOV_BATCH];
    int k, m = 0;
    fbf_status st;
    for (k = 0; k < g; k++) {
        memcpy(kr->r[k] + 1, x[k] + 1, bytes);
        ref[k] = 0.0;
        if (guess && guess[k]) {
            memcpy(x[k] + 1, guess[k] + 1, bytes);
            gx[m] = x[k], gq[m++] = kr->q[k];
        } else {
            memset(x[k] + 1, 0, bytes);
        }
    }
    if (m) multiply(kr, d, s->p->NVertex, gx, gq, m);
    for (k = 0; k < g; k++) {
        int i;
        if (guess && guess[k]) {
            for (i = 1; i <= s->p->NVertex; i++) kr->r[k][i] -= kr->q[k][i];
            ref[k] = dot(x[k], kr->q[k], s->p->NVertex);
        }
        memcpy(kr->z[k] + 1, kr->r[k] + 1, bytes);
    }
    if ((st = s->solver->solve_many(s, pd, kr->z, g)) != FBF_OK) return st;
    for (k = 0; k < g; k++) {
        memcpy(kr->p[k] + 1, kr->z[k] + 1, bytes);
        rz[k] = dot(kr->r[k], kr->z[k], s->p->NVertex);
        if (rz[k] > ref[k]) ref[k] = rz[k];
    }
    return FBF_OK;
}

static fbf_status pcg(fbf__system *s, int d, int pd, double *const *x, const double *const *guess,
                      int g)
{
    fbf__krylov *kr = s->krylov;
    const int N = s->p->NVertex;
    const double tol2 = FBF__KRYLOV_TOLERANCE * FBF__KRYLOV_TOLERANCE;
    double rz[KRYLOV_BATCH], rz0[KRYLOV_BATCH];
    double *ap[KRYLOV_BATCH], *aq[KRYLOV_BATCH], *ar[KRYLOV_BATCH], *az[KRYLOV_BATCH];
    int live[KRYLOV_BATCH], a, k, it;
    fbf_status st;
    if ((st = start(s, d, pd, x, guess, g, rz, rz0)) != FBF_OK) return st;
    for (it = 0;; it++) {
        for (a = 0, k = 0; k < g; k++) /* the vectors still iterating */
            if (rz[k] > tol2 * rz0[k]) {
                live[a] = k;
                ap[a] = kr->p[k], aq[a] = kr->q[k], ar[a] = kr->r[k], az[a] = kr->z[k];
                a++;
            }
        if (a == 0) break;
        if (it == s->refactor_iterations) {
            s->krylov_failed = 1;
            return FBF_E_DIVERGED;
        }
        multiply(kr, d, N, ap, aq, a);
        for (k = 0; k < a; k++) {
            const double alpha = rz[live[k]] / dot(ap[k], aq[k], N);
            double *xk = x[live[k]];
            int i;
            if (!(alpha > 0.0) || !fbf__is_finite(alpha)) { /* not positive definite */
                s->krylov_failed = 1;
                return FBF_E_DIVERGED;
            }
            for (i = 1; i <= N; i++) {
                xk[i] += alpha * ap[k][i];
                ar[k][i] -= alpha * aq[k][i];
            }
            memcpy(az[k] + 1, ar[k] + 1, (size_t)N * sizeof(double));
        }
        if ((st = s->solver->solve_many(s, pd, az, a)) != FBF_OK) return st;
        for (k = 0; k < a; k++) {
            const double next = dot(ar[k], az[k], N), beta = next / rz[live[k]];
            int i;
            for (i = 1; i <= N; i++) ap[k][i] = az[k][i] + beta * ap[k][i];
            rz[live[k]] = next;
        }
        s->krylov_iterations++;
    }
    return FBF_OK;
}

fbf_status fbf__krylov_solve_blocks(fbf__system *s, double *const *y, const double *const *guess,
                                    int m)
{
    const int D = s->p->Dim;
    double *chunk[KRYLOV_BATCH];
    const double *hint[KRYLOV_BATCH];
    fbf_status st = FBF_OK;
    int d, k, g;
    s->krylov_failed = 0;
    if (s->distinct == 1) { /* one matrix for every axis: all D m vectors together */
        for (k = 0; k < D * m && st == FBF_OK; k += KRYLOV_BATCH) {
            g = D * m - k < KRYLOV_BATCH ? D * m - k : KRYLOV_BATCH;
            st = pcg(s, 0, 0, y + k, guess ? guess + k : NULL, g);
        }
        return st;
    }
    for (d = 0; d < D && st == FBF_OK; d++) {
        const int pd = d < s->factor_distinct ? d : 0;
        for (k = 0; k < m && st == FBF_OK; k += g) {
            int t;
            g = m - k < KRYLOV_BATCH ? m - k : KRYLOV_BATCH;
            for (t = 0; t < g; t++) {
                chunk[t] = y[D * (k + t) + d];
                hint[t] = guess ? guess[D * (k + t) + d] : NULL;
            }
            st = pcg(s, d, pd, chunk, hint, g);
        }
    }
    return st;
}

void fbf__krylov_free(fbf__system *s)
{
    fbf__krylov *kr = s->krylov;
    int d;
    if (!kr) return;
    for (d = 0; d < 3; d++) {
        fbf_matrix_free(kr->L[d], &s->allocator);
        fbf__csc_free(&kr->K[d], &s->allocator);
    }
    fbf__free(&s->allocator, kr->block);
    fbf__free(&s->allocator, kr);
    s->krylov = NULL;
}
