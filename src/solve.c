/* The body's solvers (fbf_solver). All solve the paper's system A u = B of Eq. 4-7:
 *
 *   A = [K_x 0 0 -S_x; 0 K_y 0 -S_y; 0 0 K_z -S_z; S_x^T S_y^T S_z^T 0]
 *
 * DENSE_LU factors it whole with the paper's in-place LU; SPARSE_LU gives it to KLU. BLOCK and
 * SPARSE eliminate P (NOTES.md, "Structure worth knowing"): with y_d = K_d^-1 B_d and
 * Z_d = K_d^-1 S_d, P = (B_n - sum_d S_d . y_d) / sum_d S_d . Z_d and u_d = y_d + P Z_d. Z_d is
 * computed once per factorization, so a linear-mode step is one triangular solve pair per
 * direction. Boundary conditions are the paper's penalty (A_rr = 10^9) or exact elimination
 * (row and column r replaced by the identity, the known displacement moved to B). */
#include "system.h"
#include "internal.h"
#include "solver.h"

#include <stdint.h>
#include <string.h>

#if defined(FBF_HAVE_SUITESPARSE) && FBF_HAVE_SUITESPARSE
#define HAVE_SPARSE 1
#else
#define HAVE_SPARSE 0
#endif

static int fixed(const fbf__system *s, int i, int d)
{
    return s->p->Fixed[i + d * s->p->NVertex] != 0;
}

fbf_status fbf__system_choose(fbf__system *s, fbf_paper *p, const fbf_allocator *a,
                              fbf_solver asked, fbf_bc bc, char *err, size_t size)
{
    if (bc != FBF_BC_PENALTY && bc != FBF_BC_ELIMINATE) {
        fbf__message(err, size, "bc %d is not an fbf_bc", (int)bc);
        return FBF_E_INVALID_ARGUMENT;
    }
    if ((int)asked < FBF_SOLVER_AUTO || asked > FBF_SOLVER_SPARSE_LU) {
        fbf__message(err, size, "solver %d is not an fbf_solver", (int)asked);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (!HAVE_SPARSE && (asked == FBF_SOLVER_SPARSE || asked == FBF_SOLVER_SPARSE_LU)) {
        fbf__message(err, size, "this build has no SuiteSparse (built with SUITESPARSE=0)");
        return FBF_E_UNSUPPORTED;
    }
    s->p = p;
    s->allocator = fbf__allocator_or_default(a);
    if (asked == FBF_SOLVER_AUTO)
        asked = HAVE_SPARSE && (p->FiberCutoff > 0.0 || p->Kept) ? FBF_SOLVER_SPARSE
                                                                  : FBF_SOLVER_BLOCK;
    s->kind = asked;
    s->bc = bc;
    return FBF_OK;
}

/* K_x = K_y = K_z when the moduli are equal and every vertex is fixed in all axes or none. */
static int distinct_blocks(const fbf__system *s)
{
    int i;
    const int D = s->p->Dim;
    if (s->p->Yx != s->p->Yy || (D == 3 && s->p->Yx != s->p->Yz)) return D;
    for (i = 1; i <= s->p->NVertex; i++)
        if (fixed(s, i, 0) != fixed(s, i, 1) || (D == 3 && fixed(s, i, 0) != fixed(s, i, 2)))
            return D;
    return 1;
}

static double *vector(fbf__system *s, double **v)
{
    if (!*v) *v = fbf__calloc(&s->allocator, (size_t)s->p->NVertex + 1, sizeof **v);
    return *v;
}

/* The arrays every solver needs, allocated on first use and kept. */
static fbf_status prepare(fbf__system *s)
{
    int d, k;
    for (d = 0; d < 3; d++) /* all three even in 2D: S_z = 0 keeps the sums right */
        if (!vector(s, &s->S[d]) || !vector(s, &s->Z[d])) return FBF_E_NOMEM;
    for (k = 0; k < 7; k++)
        if (!vector(s, &s->snap[k])) return FBF_E_NOMEM;
    return vector(s, &s->row) ? FBF_OK : FBF_E_NOMEM;
}

/* Records the geometry of the matrix and its S_d (zero where ELIMINATE removes the unknown). */
static void snapshot(fbf__system *s)
{
    const double *src[7] = {s->p->X, s->p->Y, s->p->Z, s->p->PerpendicularVertex,
                            s->p->PerpendicularVertexX, s->p->PerpendicularVertexY,
                            s->p->PerpendicularVertexZ};
    int k, i, d;
    for (k = 0; k < 7; k++)
        memcpy(s->snap[k], src[k], ((size_t)s->p->NVertex + 1) * sizeof(double));
    for (d = 0; d < 3; d++)
        for (i = 1; i <= s->p->NVertex; i++)
            s->S[d][i] = d >= s->p->Dim || (s->bc == FBF_BC_ELIMINATE && fixed(s, i, d))
                             ? 0.0
                             : s->snap[4 + d][i];
}

/* ELIMINATE on a dense matrix m[1..n][1..n]: unknown r of vertex i, direction d, at r = i + dN
 * (offset 0 for a K_d block, dN for the paper's A). */
static void eliminate_dense(fbf__system *s, double **m, int n, int d, int offset)
{
    int i, j;
    for (i = 1; i <= s->p->NVertex; i++) {
        int r = i + offset;
        if (!fixed(s, i, d)) continue;
        for (j = 1; j <= n; j++) m[r][j] = m[j][r] = 0.0;
        m[r][r] = 1.0;
    }
}

static fbf_status factor_dense_lu(fbf__system *s)
{
    double t0 = fbf__seconds();
    fbf_status st = fbf_matrix_A(s->p);
    int d;
    if (st == FBF_OK && s->bc == FBF_BC_ELIMINATE)
        for (d = 0; d < s->p->Dim; d++) eliminate_dense(s, s->p->A, s->p->n, d, d * s->p->NVertex);
    s->timings->assembly += fbf__seconds() - t0;
    t0 = fbf__seconds();
    if (st == FBF_OK) st = fbf_lu_decompose(s->p->A, s->p->n, s->p->indx, NULL);
    s->timings->factor += fbf__seconds() - t0;
    return st;
}

/* Column j of K_d (by symmetry, row j) with its boundary conditions, into s->row. */
static fbf_status block_column(fbf__system *s, int d, int j)
{
    double *row = s->row;
    fbf_status st = fbf__stiffness_row(s->p, j, d, row);
    int i;
    if (st != FBF_OK) return st;
    if (!fixed(s, j, d)) {
        if (s->bc == FBF_BC_ELIMINATE)
            for (i = 1; i <= s->p->NVertex; i++)
                if (fixed(s, i, d)) row[i] = 0.0;
        return FBF_OK;
    }
    if (s->bc == FBF_BC_ELIMINATE) {
        memset(row + 1, 0, (size_t)s->p->NVertex * sizeof *row);
        row[j] = 1.0;
    } else {
        row[j] = s->p->FixedDiagonal;
    }
    return FBF_OK;
}

/* The lower triangle of K_d with its boundary conditions, row by row (block_column). */
static fbf_status assemble_block(fbf__system *s, int d, double **K)
{
    fbf_status st;
    int i;
    for (i = 1; i <= s->p->NVertex; i++) {
        if ((st = block_column(s, d, i)) != FBF_OK) return st;
        memcpy(K[i] + 1, s->row + 1, (size_t)i * sizeof(double));
    }
    return FBF_OK;
}

static fbf_status factor_block(fbf__system *s)
{
    double t0;
    fbf_status st = FBF_OK;
    int d;
    for (d = 0; d < s->distinct && st == FBF_OK; d++) {
        if (!s->K[d] && !(s->K[d] = fbf__lower_alloc(s->p->NVertex, &s->allocator)))
            return FBF_E_NOMEM;
        t0 = fbf__seconds();
        st = assemble_block(s, d, s->K[d]);
        s->timings->assembly += fbf__seconds() - t0;
        t0 = fbf__seconds();
        if (st == FBF_OK) st = fbf__cholesky_decompose(s->K[d], s->p->NVertex);
        s->timings->factor += fbf__seconds() - t0;
    }
    return st;
}

/* Makes room for `entries` CSC entries of an n-column matrix. */
static fbf_status reserve_csc(fbf__system *s, size_t entries, int n)
{
    if (!s->colptr && !(s->colptr = fbf__calloc(&s->allocator, (size_t)n + 1, sizeof(int))))
        return FBF_E_NOMEM;
    if (entries <= s->capacity) return FBF_OK;
    fbf__free(&s->allocator, s->rowind);
    fbf__free(&s->allocator, s->values);
    s->capacity = 0;
    s->rowind = fbf__calloc(&s->allocator, entries, sizeof(int));
    s->values = fbf__calloc(&s->allocator, entries, sizeof(double));
    if (!s->rowind || !s->values) return FBF_E_NOMEM;
    s->capacity = entries;
    return FBF_OK;
}

/* Appends the nonzeros of s->row[first..last] (and always the diagonal entry `diag`) to the
 * CSC scratch, as rows (i - 1 + offset). */
static void append(fbf__system *s, size_t *nz, int first, int last, int diag, int offset)
{
    int i;
    for (i = first; i <= last; i++)
        if (s->row[i] != 0.0 || i == diag) {
            s->rowind[*nz] = i - 1 + offset;
            s->values[(*nz)++] = s->row[i];
        }
}

/* The upper triangle of K_d in CSC. A fiber-less pair is a structural zero. */
static fbf_status csc_upper_block(fbf__system *s, int d)
{
    size_t nz = 0;
    fbf_status st;
    int j;
    const size_t N = (size_t)s->p->NVertex;
    if ((st = reserve_csc(s, N * (N + 1) / 2, s->p->NVertex)) != FBF_OK) return st;
    for (j = 1; j <= s->p->NVertex; j++) {
        s->colptr[j - 1] = (int)nz;
        if ((st = block_column(s, d, j)) != FBF_OK) return st;
        append(s, &nz, 1, j, j, 0);
    }
    s->colptr[s->p->NVertex] = (int)nz;
    return FBF_OK;
}

static fbf_status factor_sparse(fbf__system *s)
{
    fbf_status st = FBF_OK;
    double t0;
    int d;
    for (d = 0; d < s->distinct && st == FBF_OK; d++) {
        if (!s->chol[d] && (st = fbf__sparse_chol_create(&s->allocator, &s->chol[d])) != FBF_OK)
            return st;
        t0 = fbf__seconds();
        st = csc_upper_block(s, d);
        s->timings->assembly += fbf__seconds() - t0;
        t0 = fbf__seconds();
        if (st == FBF_OK)
            st = fbf__sparse_chol_factor(s->chol[d], s->p->NVertex, s->colptr, s->rowind,
                                         s->values);
        s->timings->factor += fbf__seconds() - t0;
    }
    return st;
}

/* The paper's whole system in CSC: block columns from K_d, the volume row S_d, the pressure
 * column -S_d (Eq. 3-5). */
static fbf_status csc_full(fbf__system *s)
{
    const int N = s->p->NVertex, n = s->p->n;
    size_t nz = 0;
    fbf_status st;
    int d, i, j;
    const int D = s->p->Dim;
    if ((st = reserve_csc(s, (size_t)D * N * N + 2 * (size_t)D * N + 1, n)) != FBF_OK) return st;
    for (d = 0; d < D; d++)
        for (j = 1; j <= N; j++) {
            s->colptr[j - 1 + d * N] = (int)nz;
            if ((st = block_column(s, d, j)) != FBF_OK) return st;
            append(s, &nz, 1, N, j, d * N);
            if (s->S[d][j] != 0.0) {
                s->rowind[nz] = n - 1;
                s->values[nz++] = s->S[d][j];
            }
        }
    s->colptr[n - 1] = (int)nz;
    for (d = 0; d < D; d++)
        for (i = 1; i <= N; i++) {
            if (s->S[d][i] == 0.0 || (s->bc == FBF_BC_ELIMINATE && fixed(s, i, d))) continue;
            s->rowind[nz] = i - 1 + d * N;
            s->values[nz++] = -s->S[d][i];
        }
    s->colptr[n] = (int)nz;
    return FBF_OK;
}

static fbf_status factor_sparse_lu(fbf__system *s)
{
    fbf_status st = FBF_OK;
    double t0;
    if (!s->klu && (st = fbf__sparse_lu_create(&s->allocator, &s->klu)) != FBF_OK) return st;
    t0 = fbf__seconds();
    st = csc_full(s);
    s->timings->assembly += fbf__seconds() - t0;
    t0 = fbf__seconds();
    if (st == FBF_OK) st = fbf__sparse_lu_factor(s->klu, s->p->n, s->colptr, s->rowind, s->values);
    s->timings->factor += fbf__seconds() - t0;
    return st;
}

/* Three work vectors whose element 1 is 64-byte aligned, like the rows of fbf_matrix_alloc:
 * the dense solves run about 1.5x faster on aligned vectors than on B's 8-byte offset blocks. */
static fbf_status work_vectors(fbf__system *s)
{
    const size_t stride = ((size_t)s->p->NVertex + 1 + 7) / 8 * 8;
    size_t shift;
    int d;
    if (s->work_block) return FBF_OK;
    if (!(s->work_block = fbf__calloc(&s->allocator, 3 * stride + 8, sizeof(double))))
        return FBF_E_NOMEM;
    shift = (15 - ((uintptr_t)s->work_block / sizeof(double)) % 8) % 8;
    for (d = 0; d < 3; d++) s->work[d] = s->work_block + shift + d * stride;
    return FBF_OK;
}

/* y_d = K_d^-1 y_d for the Dim blocks y[d][1..N] at once (one pass over a shared factor). */
/* (The factors passed fbf__cholesky_decompose, and fbf__system_solve checked B.) */
static fbf_status solve_blocks(fbf__system *s, double *const y[3])
{
    const size_t bytes = (size_t)s->p->NVertex * sizeof(double);
    fbf_status st = FBF_OK;
    int d;
    if (s->kind == FBF_SOLVER_SPARSE) { /* CHOLMOD is 0-based */
        for (d = 0; d < s->p->Dim && st == FBF_OK; d++)
            st = fbf__sparse_chol_solve(s->chol[s->distinct == 1 ? 0 : d], y[d] + 1);
        return st;
    }
    if ((st = work_vectors(s)) != FBF_OK) return st;
    for (d = 0; d < s->p->Dim; d++) memcpy(s->work[d] + 1, y[d] + 1, bytes);
    if (s->distinct == 1) {
        st = fbf__cholesky_solve_factored(s->K[0], s->p->NVertex, s->work, s->p->Dim);
    } else {
        for (d = 0; d < s->p->Dim && st == FBF_OK; d++)
            st = fbf__cholesky_solve_factored(s->K[d], s->p->NVertex, s->work + d, 1);
    }
    for (d = 0; st == FBF_OK && d < s->p->Dim; d++) memcpy(y[d] + 1, s->work[d] + 1, bytes);
    return st;
}

/* Z_d = K_d^-1 S_d and their sum of S_d . Z_d: once per factorization. */
static fbf_status pressure_response(fbf__system *s)
{
    double *const z[3] = {s->Z[0], s->Z[1], s->Z[2]};
    fbf_status st;
    int d;
    for (d = 0; d < s->p->Dim; d++)
        memcpy(s->Z[d], s->S[d], ((size_t)s->p->NVertex + 1) * sizeof(double));
    if ((st = solve_blocks(s, z)) != FBF_OK) return st;
    s->SZ = 0.0;
    for (d = 0; d < s->p->Dim; d++) s->SZ += fbf__dot(s->S[d], s->Z[d], 1, s->p->NVertex + 1);
    return s->SZ > 0.0 ? FBF_OK : FBF_E_SINGULAR; /* S = 0: no volume to keep */
}

fbf_status fbf__system_factor(fbf__system *s, fbf_timings *timings)
{
    fbf_status st;
    s->timings = timings;
    if ((st = prepare(s)) != FBF_OK) return st;
    s->distinct = distinct_blocks(s);
    snapshot(s);
    switch (s->kind) {
    case FBF_SOLVER_DENSE_LU: return factor_dense_lu(s);
    case FBF_SOLVER_SPARSE_LU: return factor_sparse_lu(s);
    case FBF_SOLVER_SPARSE: st = factor_sparse(s); break;
    default: st = factor_block(s); break;
    }
    if (st == FBF_OK) {
        double t0 = fbf__seconds();
        st = pressure_response(s);
        s->timings->factor += fbf__seconds() - t0;
    }
    return st;
}

/* ELIMINATE with a moving support: the known increment delta of unknown (i, d) leaves the
 * system as B_j -= K_d[j][i] delta and B_n -= S_i,d delta, with K_d of the matrix's geometry. */
static fbf_status move_known_to_rhs(fbf__system *s, double *B, int i, int d, double delta)
{
    fbf_paper q = *s->p; /* the paper's view of the matrix's geometry */
    fbf_status st;
    int j;
    q.X = s->snap[0];
    q.Y = s->snap[1];
    q.Z = s->snap[2];
    q.PerpendicularVertex = s->snap[3];
    if ((st = fbf__stiffness_row(&q, i, d, s->row)) != FBF_OK) return st;
    for (j = 1; j <= s->p->NVertex; j++)
        if (j != i && !fixed(s, j, d)) B[j + d * s->p->NVertex] -= s->row[j] * delta;
    B[s->p->n] -= s->snap[4 + d][i] * delta;
    return FBF_OK;
}

/* Boundary conditions on the right-hand side: delta[r], r in 1..n-1, is the increment of the
 * prescribed displacement of unknown r (NULL: none). */
static fbf_status rhs_boundary(fbf__system *s, double *B, const double *delta)
{
    const int N = s->p->NVertex;
    fbf_status st;
    int i, d;
    for (d = 0; d < s->p->Dim; d++)
        for (i = 1; i <= N; i++) {
            const int r = i + d * N;
            const double dr = delta ? delta[r] : 0.0;
            if (!fixed(s, i, d)) continue;
            if (s->bc == FBF_BC_PENALTY) {
                B[r] += s->p->FixedDiagonal * dr; /* 10^9 u_r = 10^9 delta */
                continue;
            }
            if (dr != 0.0 && (st = move_known_to_rhs(s, B, i, d, dr)) != FBF_OK) return st;
        }
    if (s->bc == FBF_BC_ELIMINATE)
        for (d = 0; d < s->p->Dim; d++)
            for (i = 1; i <= N; i++)
                if (fixed(s, i, d)) B[i + d * N] = delta ? delta[i + d * N] : 0.0;
    return FBF_OK;
}

static fbf_status solve_eliminated(fbf__system *s, double *B)
{
    const int N = s->p->NVertex, D = s->p->Dim;
    double *const y[3] = {B, B + N, B + 2 * N}; /* 1-based views of the blocks of B */
    double P, num = B[s->p->n];
    fbf_status st = solve_blocks(s, y);
    int d, i;
    if (st != FBF_OK) return st;
    for (d = 0; d < D; d++) num -= fbf__dot(s->S[d], B + d * N, 1, N + 1);
    P = num / s->SZ;
    for (d = 0; d < D; d++)
        for (i = 1; i <= N; i++) B[i + d * N] += P * s->Z[d][i];
    B[s->p->n] = P;
    return FBF_OK;
}

fbf_status fbf__system_solve(fbf__system *s, double *B, const double *delta)
{
    fbf_status st = rhs_boundary(s, B, delta);
    int r;
    if (st != FBF_OK) return st;
    for (r = 1; r <= s->p->n; r++) /* with the boundary terms (a huge prescribed displacement) */
        if (!fbf__is_finite(B[r])) return FBF_E_NOT_FINITE;
    switch (s->kind) {
    case FBF_SOLVER_DENSE_LU: return fbf_lu_backsubstitute(s->p->A, s->p->n, s->p->indx, B);
    case FBF_SOLVER_SPARSE_LU: return fbf__sparse_lu_solve(s->klu, B + 1);
    default: return solve_eliminated(s, B);
    }
}

void fbf__system_free(fbf__system *s)
{
    int d, k;
    for (d = 0; d < 3; d++) {
        fbf_matrix_free(s->K[d], &s->allocator);
        fbf__sparse_chol_destroy(s->chol[d]);
        fbf__free(&s->allocator, s->S[d]);
        fbf__free(&s->allocator, s->Z[d]);
    }
    for (k = 0; k < 7; k++) fbf__free(&s->allocator, s->snap[k]);
    fbf__free(&s->allocator, s->work_block);
    fbf__sparse_lu_destroy(s->klu);
    fbf__free(&s->allocator, s->colptr);
    fbf__free(&s->allocator, s->rowind);
    fbf__free(&s->allocator, s->values);
    fbf__free(&s->allocator, s->row);
    memset(s, 0, sizeof *s);
}

fbf_status fbf_paper_solve(fbf_paper *p, fbf_solver solver, fbf_bc bc)
{
    fbf__system s;
    fbf_timings t;
    fbf_status st;
    if (!p || !p->X || !p->B) return FBF_E_INVALID_ARGUMENT;
    memset(&s, 0, sizeof s);
    memset(&t, 0, sizeof t);
    st = fbf__system_choose(&s, p, &p->allocator, solver, bc, NULL, 0);
    if (st == FBF_OK) st = fbf__system_factor(&s, &t);
    if (st == FBF_OK) st = fbf__system_solve(&s, p->B, NULL);
    fbf__system_free(&s);
    return st;
}
