/* The body's solvers (fbf_solver) behind one interface. All solve the paper's system A u = B of
 * Eq. 4-7:
 *
 *   A = [K_x 0 0 -S_x; 0 K_y 0 -S_y; 0 0 K_z -S_z; S_x^T S_y^T S_z^T 0]
 *
 * Each solver is a row of the table below and a file (solve.h). The rows that factor the blocks
 * K_d alone leave P to this file (docs/method.md, Eq. 12): with y_d = K_d^-1 B_d and
 * Z_d = K_d^-1 S_d, P = (B_n - sum_d S_d . y_d) / sum_d S_d . Z_d and u_d = y_d + P Z_d. Z_d is
 * computed once per factorization, so a linear-mode step is one triangular solve pair per
 * direction. Boundary conditions are the paper's penalty (A_rr = 10^9) or exact elimination
 * (row and column r replaced by the identity, the known displacement moved to B). */
#include "solve.h"

#include "assembly.h"
#include "common.h"
#include "krylov.h"
#include "timer.h"

#include <string.h>

#if defined(FBF_HAVE_SUITESPARSE) && FBF_HAVE_SUITESPARSE
#define HAVE_SPARSE 1
#else
#define HAVE_SPARSE 0
#endif

/* ---------------------------------------------------------------------------------------------
 * The table (one row per fbf_solver after AUTO, in order).
 */
extern const fbf__solver_row fbf__solver_dense_lu, fbf__solver_block, fbf__solver_sparse,
    fbf__solver_sparse_lu;

static const fbf__solver_row *const solver_rows[] = {&fbf__solver_dense_lu, &fbf__solver_block,
                                                     &fbf__solver_sparse, &fbf__solver_sparse_lu};
enum { SOLVER_ROWS = sizeof solver_rows / sizeof solver_rows[0] };

int fbf__solver_count(void) { return SOLVER_ROWS; }

const fbf__solver_row *fbf__solver_row_at(int i)
{
    return i >= 0 && i < SOLVER_ROWS ? solver_rows[i] : NULL;
}

const fbf__solver_row *fbf__solver_find(fbf_solver id)
{
    int i;
    for (i = 0; i < SOLVER_ROWS; i++)
        if (solver_rows[i]->id == id) return solver_rows[i];
    return NULL;
}

const char *fbf_solver_name(fbf_solver solver)
{
    const fbf__solver_row *r = fbf__solver_find(solver);
    return solver == FBF_SOLVER_AUTO ? "auto" : r ? r->name : NULL;
}

int fbf_solver_available(fbf_solver solver)
{
    const fbf__solver_row *r = fbf__solver_find(solver);
    return solver == FBF_SOLVER_AUTO || (r && (HAVE_SPARSE || !r->needs_sparse));
}

fbf_status fbf__solve_each(fbf__system *s, int d, double *const *x, int m)
{
    fbf_status st = FBF_OK;
    int k;
    for (k = 0; k < m && st == FBF_OK; k++) st = s->solver->solve(s, d, x[k]);
    return st;
}

/* ---------------------------------------------------------------------------------------------
 * Choosing and factoring.
 */

int fbf__system_fixed(const fbf__system *s, int i, int d)
{
    return s->fixed[i + d * s->p->NVertex] != 0;
}

/* The solver can hold p's vertices (its row's max_vertices). */
static int fits(fbf_solver id, const fbf_paper *p)
{
    const fbf__solver_row *r = fbf__solver_find(id);
    return r && (r->max_vertices == 0 || p->NVertex <= r->max_vertices);
}

/* FBF_SOLVER_AUTO: the available row of highest rank for p's matrix that holds p (solve.h). */
static fbf_solver automatic(const fbf_paper *p)
{
    const int sparse = p->FiberCutoff > 0.0 || p->Kept != NULL;
    const fbf__solver_row *best = NULL;
    int i;
    for (i = 0; i < fbf__solver_count(); i++) {
        const fbf__solver_row *r = fbf__solver_row_at(i);
        if (r->auto_rank[sparse] > 0 && fbf_solver_available(r->id) && fits(r->id, p) &&
            (!best || r->auto_rank[sparse] > best->auto_rank[sparse]))
            best = r;
    }
    return best ? best->id : FBF_SOLVER_BLOCK;
}

fbf_status fbf__system_choose(fbf__system *s, fbf_paper *p, const fbf_allocator *a,
                              fbf_solver asked, fbf_bc bc, char *err, size_t size)
{
    const fbf__solver_row *row;
    if (bc != FBF_BC_PENALTY && bc != FBF_BC_ELIMINATE) {
        fbf__message(err, size, "bc %d is not an fbf_bc", (int)bc);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (asked == FBF_SOLVER_AUTO) asked = automatic(p);
    if (!(row = fbf__solver_find(asked))) {
        fbf__message(err, size, "solver %d is not an fbf_solver", (int)asked);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (!fbf_solver_available(asked)) {
        fbf__message(err, size, "solver %s: this build has no SuiteSparse (built with "
                                "SUITESPARSE=0)", row->name);
        return FBF_E_UNSUPPORTED;
    }
    if (!fits(asked, p)) {
        fbf__message(err, size, "solver %s holds at most %d vertices and the mesh has %d: "
                     "use FBF_SOLVER_BLOCK", row->name, row->max_vertices, p->NVertex);
        return FBF_E_UNSUPPORTED;
    }
    s->p = p;
    s->allocator = fbf__allocator_or_default(a);
    s->solver = row;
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
        if (fbf__system_fixed(s, i, 0) != fbf__system_fixed(s, i, 1) ||
            (D == 3 && fbf__system_fixed(s, i, 0) != fbf__system_fixed(s, i, 2)))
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
        if (!vector(s, &s->S[d]) || !vector(s, &s->Z[d]) || !vector(s, &s->last_y[d]) ||
            !vector(s, &s->last_z[d]))
            return FBF_E_NOMEM;
    for (k = 0; k < 7; k++)
        if (!vector(s, &s->snap[k])) return FBF_E_NOMEM;
    if (!s->fixed && !(s->fixed = fbf__calloc(&s->allocator, (size_t)s->p->n, sizeof(int))))
        return FBF_E_NOMEM;
    if (!s->row) s->row = fbf__calloc(&s->allocator, 3 * (size_t)s->p->NVertex + 1, sizeof *s->row);
    return s->row ? FBF_OK : FBF_E_NOMEM;
}

/* The fixed set of the matrix about to be made. */
static void take_fixed(fbf__system *s)
{
    memcpy(s->fixed, s->p->Fixed, (size_t)s->p->n * sizeof(int));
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
            s->S[d][i] = d >= s->p->Dim || (s->bc == FBF_BC_ELIMINATE && fbf__system_fixed(s, i, d))
                             ? 0.0
                             : s->snap[4 + d][i];
}

fbf_status fbf__system_block_column(fbf__system *s, int d, int j)
{
    double *row = s->row;
    fbf_status st = fbf__stiffness_row(s->p, j, d, row);
    int i;
    if (st != FBF_OK) return st;
    if (!fbf__system_fixed(s, j, d)) {
        if (s->bc == FBF_BC_ELIMINATE)
            for (i = 1; i <= s->p->NVertex; i++)
                if (fbf__system_fixed(s, i, d)) row[i] = 0.0;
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

fbf_status fbf__csc_reserve(fbf__csc *c, const fbf_allocator *a, size_t entries, int n)
{
    if (!c->colptr && !(c->colptr = fbf__calloc(a, (size_t)n + 1, sizeof(int))))
        return FBF_E_NOMEM;
    if (entries <= c->capacity) return FBF_OK;
    fbf__free(a, c->rowind);
    fbf__free(a, c->values);
    c->capacity = 0;
    c->rowind = fbf__calloc(a, entries, sizeof(int));
    c->values = fbf__calloc(a, entries, sizeof(double));
    if (!c->rowind || !c->values) return FBF_E_NOMEM;
    c->capacity = entries;
    return FBF_OK;
}

void fbf__csc_append(fbf__csc *c, const double *row, size_t *nz, int first, int last, int diag,
                     int offset)
{
    int i;
    for (i = first; i <= last; i++)
        if (row[i] != 0.0 || i == diag) {
            c->rowind[*nz] = i - 1 + offset;
            c->values[(*nz)++] = row[i];
        }
}

void fbf__csc_free(fbf__csc *c, const fbf_allocator *a)
{
    fbf__free(a, c->colptr);
    fbf__free(a, c->rowind);
    fbf__free(a, c->values);
    memset(c, 0, sizeof *c);
}

/* y_d = K_d^-1 y_d for the Dim blocks y[d][1..N] of each of m right-hand sides, y[Dim k + d]:
 * all of them in one call when the blocks are equal (one pass over a shared factor). */
static fbf_status solve_blocks(fbf__system *s, double *const *y, const double *const *guess,
                               int m)
{
    enum { BATCH = 8 };
    const int D = s->p->Dim;
    double *yd[BATCH];
    fbf_status st = FBF_OK;
    int d, k0, k;
    if (!s->factor_current) return fbf__krylov_solve_blocks(s, y, guess, m);
    if (s->distinct == 1) return s->solver->solve_many(s, 0, y, D * m);
    for (d = 0; d < D && st == FBF_OK; d++)
        for (k0 = 0; k0 < m && st == FBF_OK; k0 += BATCH) {
            const int g = m - k0 < BATCH ? m - k0 : BATCH;
            for (k = 0; k < g; k++) yd[k] = y[D * (k0 + k) + d];
            st = s->solver->solve_many(s, d, yd, g);
        }
    return st;
}

/* SZ = sum_d S_d . Z_d of the Z_d just solved for. */
static fbf_status pressure_sum(fbf__system *s)
{
    int d;
    s->SZ = 0.0;
    for (d = 0; d < s->p->Dim; d++) s->SZ += fbf__dot(s->S[d], s->Z[d], 1, s->p->NVertex + 1);
    s->z_pending = 0;
    return s->SZ > 0.0 ? FBF_OK : FBF_E_SINGULAR; /* S = 0: no volume to keep */
}

/* Z_d = K_d^-1 S_d and their sum of S_d . Z_d: once per factorization. */
static fbf_status pressure_response(fbf__system *s)
{
    double *const z[3] = {s->Z[0], s->Z[1], s->Z[2]};
    fbf_status st;
    int d;
    for (d = 0; d < s->p->Dim; d++)
        memcpy(s->Z[d], s->S[d], ((size_t)s->p->NVertex + 1) * sizeof(double));
    if ((st = solve_blocks(s, z, NULL, 1)) != FBF_OK) return st;
    return pressure_sum(s);
}

/* The whole-system solvers: A (u, P) = e_n gives u = Z / SZ and P = 1 / SZ (the volume row
 * asks for a unit volume, the pressure that makes it is 1 / SZ), so Z = u / P. */
static fbf_status pressure_response_whole(fbf__system *s)
{
    const int N = s->p->NVertex, n = s->p->n;
    fbf_status st;
    int d, i;
    if (!s->unit && !(s->unit = fbf__calloc(&s->allocator, (size_t)n + 1, sizeof *s->unit)))
        return FBF_E_NOMEM;
    memset(s->unit, 0, ((size_t)n + 1) * sizeof *s->unit);
    s->unit[n] = 1.0;
    if ((st = fbf__system_solve(s, s->unit, NULL)) != FBF_OK) return st;
    if (!(s->unit[n] > 0.0) || !fbf__is_finite(s->unit[n])) return FBF_E_SINGULAR;
    s->SZ = 1.0 / s->unit[n];
    for (d = 0; d < 3; d++)
        for (i = 1; i <= N; i++) s->Z[d][i] = d < s->p->Dim ? s->unit[i + d * N] * s->SZ : 0.0;
    return FBF_OK;
}

fbf_status fbf__system_factor(fbf__system *s, fbf_timings *timings)
{
    fbf_status st;
    double t0;
    s->timings = timings;
    s->generation = ++s->last_generation;
    if ((st = prepare(s)) != FBF_OK) return st;
    take_fixed(s);
    s->distinct = distinct_blocks(s);
    snapshot(s);
    s->factor_current = 0; /* until the factorization succeeds */
    if ((st = s->solver->factor(s)) != FBF_OK) return st;
    s->factor_current = 1;
    s->factor_distinct = s->distinct;
    s->z_pending = 0;
    t0 = fbf__seconds();
    st = s->solver->blocks ? pressure_response(s) : pressure_response_whole(s);
    s->timings->factor += fbf__seconds() - t0;
    return st;
}

fbf_status fbf__system_update(fbf__system *s, fbf_timings *timings)
{
    fbf_status st;
    if (!s->solver->blocks || !s->data || s->generation == 0) return FBF_E_UNSUPPORTED;
    s->timings = timings;
    s->generation = ++s->last_generation;
    s->factor_current = 0;
    take_fixed(s); /* the body refactors when its fixes changed: the factor's set */
    s->distinct = distinct_blocks(s);
    snapshot(s);
    if ((st = fbf__krylov_assemble(s)) != FBF_OK) return st;
    s->z_pending = 1;
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * Solving.
 */

/* ELIMINATE with a moving support: the known increment delta of unknown (i, d) leaves the
 * system as B_j -= K_d[j][i] delta and B_n -= S_i,d delta, with K_d of the matrix's geometry. */
/* The paper's view of the matrix's geometry (its snapshot). */
static fbf_paper matrix_geometry(const fbf__system *s)
{
    fbf_paper q = *s->p;
    q.X = s->snap[0];
    q.Y = s->snap[1];
    q.Z = s->snap[2];
    q.PerpendicularVertex = s->snap[3];
    return q;
}

fbf_status fbf__system_matrix_row(const fbf__system *s, int i, int d, double *row)
{
    const fbf_paper q = matrix_geometry(s);
    return fbf__stiffness_row(&q, i, d, row);
}

fbf_status fbf__system_coupled_row(const fbf__system *s, int i, int d, double *row)
{
    const int N = s->p->NVertex;
    fbf_paper q;
    if (!s->elastic_K) {
        memset(row + 1, 0, 3 * (size_t)N * sizeof *row);
        return fbf__system_matrix_row(s, i, d, row + d * N);
    }
    q = matrix_geometry(s); /* for the surface tension's part */
    fbf__elastic_row(&q, s->elastic_K, i, d, row);
    return FBF_OK;
}

/* The fiber model's K_d touches axis d only; the elastic model's rows couple the axes. */
static fbf_status move_known_to_rhs(fbf__system *s, double *B, int i, int d, double delta)
{
    const int N = s->p->NVertex, e0 = s->elastic_K ? 0 : d, e1 = s->elastic_K ? 2 : d;
    fbf_status st;
    int j, e;
    if ((st = fbf__system_coupled_row(s, i, d, s->row)) != FBF_OK) return st;
    for (e = e0; e <= e1; e++)
        for (j = 1; j <= N; j++)
            if ((j != i || e != d) && !fbf__system_fixed(s, j, e))
                B[j + e * N] -= s->row[j + e * N] * delta;
    B[s->p->n] -= s->snap[4 + d][i] * delta;
    return FBF_OK;
}

/* Boundary conditions on the right-hand side: delta[r], r in 1..n-1, is the increment of the
 * prescribed displacement of unknown r (NULL: none). Then B must be finite (the boundary terms
 * of a huge prescribed displacement may overflow). */
static fbf_status rhs_boundary(fbf__system *s, double *B, const double *delta)
{
    const int N = s->p->NVertex;
    fbf_status st;
    int i, d, r;
    for (d = 0; d < s->p->Dim; d++)
        for (i = 1; i <= N; i++) {
            const double dr = delta ? delta[i + d * N] : 0.0;
            if (!fbf__system_fixed(s, i, d)) continue;
            if (s->bc == FBF_BC_PENALTY) {
                B[i + d * N] += s->p->FixedDiagonal * dr; /* 10^9 u_r = 10^9 delta */
                continue;
            }
            if (dr != 0.0 && (st = move_known_to_rhs(s, B, i, d, dr)) != FBF_OK) return st;
        }
    if (s->bc == FBF_BC_ELIMINATE)
        for (d = 0; d < s->p->Dim; d++)
            for (i = 1; i <= N; i++)
                if (fbf__system_fixed(s, i, d)) B[i + d * N] = delta ? delta[i + d * N] : 0.0;
    for (r = 1; r <= s->p->n; r++)
        if (!fbf__is_finite(B[r])) return FBF_E_NOT_FINITE;
    return FBF_OK;
}

/* u_d = y_d + P Z_d with P = (B_n - sum_d S_d . y_d) / SZ, for B whose blocks hold y_d. */
static void add_pressure_response(const fbf__system *s, double *B)
{
    const int N = s->p->NVertex, D = s->p->Dim;
    double P, num = B[s->p->n];
    int d, i;
    for (d = 0; d < D; d++) num -= fbf__dot(s->S[d], B + d * N, 1, N + 1);
    P = num / s->SZ;
    for (d = 0; d < D; d++)
        for (i = 1; i <= N; i++) B[i + d * N] += P * s->Z[d][i];
    B[s->p->n] = P;
}

/* B[0..m-1] with their boundary terms solved in place, 8 at a time. */
static fbf_status solve_prepared(fbf__system *s, double *const *B, int m)
{
    enum { BATCH = 8 };
    const int N = s->p->NVertex, D = s->p->Dim;
    double *y[3 * (BATCH + 1)]; /* 1-based views of the blocks of B (and of Z) */
    fbf_status st;
    int k0, k, d;
    if (!s->solver->blocks) return s->solver->solve_many(s, 0, B, m);
    for (k0 = 0; k0 < m; k0 += BATCH) {
        const int g = m - k0 < BATCH ? m - k0 : BATCH;
        const int with_z = s->z_pending; /* Z of a new matrix iterates with the first batch */
        const double *guess[3 * (BATCH + 1)] = {NULL};
        for (k = 0; k < g; k++)
            for (d = 0; d < D; d++) y[D * k + d] = B[k0 + k] + d * N;
        for (d = 0; d < D && m == 1 && s->last_valid; d++) guess[d] = s->last_y[d];
        for (d = 0; d < D && with_z; d++) { /* the old Z, a close guess of the new */
            memcpy(s->last_z[d], s->Z[d], ((size_t)N + 1) * sizeof(double));
            memcpy(s->Z[d], s->S[d], ((size_t)N + 1) * sizeof(double));
            y[D * g + d] = s->Z[d];
            guess[D * g + d] = s->last_z[d];
        }
        if ((st = solve_blocks(s, y, guess, g + with_z)) != FBF_OK) return st;
        if (with_z && (st = pressure_sum(s)) != FBF_OK) return st;
        for (d = 0; d < D && m == 1; d++) /* CG's next guess: y before the pressure joins */
            memcpy(s->last_y[d] + 1, B[0] + 1 + d * N, (size_t)N * sizeof(double));
        s->last_valid = m == 1 || s->last_valid;
        for (k = 0; k < g; k++) add_pressure_response(s, B[k0 + k]);
    }
    return FBF_OK;
}

fbf_status fbf__system_solve(fbf__system *s, double *B, const double *delta)
{
    fbf_status st = rhs_boundary(s, B, delta);
    return st != FBF_OK ? st : solve_prepared(s, &B, 1);
}

fbf_status fbf__system_solve_many(fbf__system *s, double *const *B, int m)
{
    fbf_status st;
    int k;
    if (!B || m < 1) return FBF_E_INVALID_ARGUMENT;
    for (k = 0; k < m; k++)
        if (!B[k]) return FBF_E_INVALID_ARGUMENT;
    for (k = 0; k < m; k++)
        if ((st = rhs_boundary(s, B[k], NULL)) != FBF_OK) return st;
    return solve_prepared(s, B, m);
}

fbf_status fbf__system_share(fbf__system *dst, const fbf__system *src)
{
    const size_t len = (size_t)src->p->NVertex + 1;
    fbf_status st;
    int d, k;
    if (!src->solver->share || src->generation == 0 || dst->data) return FBF_E_UNSUPPORTED;
    if ((st = prepare(dst)) != FBF_OK) return st;
    for (d = 0; d < 3; d++) {
        memcpy(dst->S[d], src->S[d], len * sizeof(double));
        memcpy(dst->Z[d], src->Z[d], len * sizeof(double));
        memcpy(dst->last_y[d], src->last_y[d], len * sizeof(double)); /* CG's guesses */
        memcpy(dst->last_z[d], src->last_z[d], len * sizeof(double));
    }
    dst->last_valid = src->last_valid;
    for (k = 0; k < 7; k++) memcpy(dst->snap[k], src->snap[k], len * sizeof(double));
    memcpy(dst->fixed, src->fixed, (size_t)src->p->n * sizeof(int));
    if ((st = src->solver->share(dst, src)) != FBF_OK) return st;
    dst->SZ = src->SZ;
    dst->distinct = src->distinct;
    dst->factor_distinct = src->factor_distinct;
    dst->factor_current = src->factor_current; /* 0: the next increment updates the matrix */
    dst->z_pending = src->z_pending;
    dst->generation = dst->last_generation = src->generation;
    return FBF_OK;
}

/* col[d][i + d N] = K_d^-1 e_v (block d alone; the blocks of the other axes stay 0) and the
 * pressure response of add_pressure_response: what solve_prepared gives the unit load, bit for
 * bit (its zero blocks solve to 0 and add 0 to the sums), with one solve instead of D per load
 * (and one for all three when the blocks are equal). */
static fbf_status unit_responses_blocks(fbf__system *s, int v, double *const *col)
{
    const int N = s->p->NVertex, D = s->p->Dim, n = s->p->n;
    double *raw = s->row; /* K^-1 e_v when the blocks are equal: solved once */
    fbf_status st;
    int d, e, i, have_raw = 0;
    for (d = 0; d < D; d++) {
        double *y = col[d] + d * N, P = 0.0;
        memset(col[d], 0, ((size_t)n + 1) * sizeof(double));
        if (s->bc == FBF_BC_ELIMINATE && fbf__system_fixed(s, v, d)) continue; /* B_r := 0 */
        if (have_raw) {
            memcpy(y + 1, raw + 1, (size_t)N * sizeof(double)); /* the same K */
        } else {
            y[v] = 1.0;
            if ((st = s->solver->solve(s, s->distinct == 1 ? 0 : d, y)) != FBF_OK) return st;
            if (s->distinct == 1) {
                memcpy(raw + 1, y + 1, (size_t)N * sizeof(double));
                have_raw = 1;
            }
        }
        P = -fbf__dot(s->S[d], y, 1, N + 1) / s->SZ;
        for (e = 0; e < D; e++)
            for (i = 1; i <= N; i++) col[d][i + e * N] += P * s->Z[e][i];
        col[d][n] = P;
    }
    return FBF_OK;
}

fbf_status fbf__system_unit_responses(fbf__system *s, int v, double *const *col)
{
    const int N = s->p->NVertex;
    int d;
    if (s->solver->blocks && s->factor_current) return unit_responses_blocks(s, v, col);
    for (d = 0; d < 3; d++) {
        memset(col[d], 0, ((size_t)s->p->n + 1) * sizeof(double));
        if (d < s->p->Dim) col[d][v + d * N] = 1.0;
    }
    return fbf__system_solve_many(s, col, s->p->Dim);
}

void fbf__system_free(fbf__system *s)
{
    int d, k;
    if (s->solver) s->solver->free(s);
    fbf__krylov_free(s);
    for (d = 0; d < 3; d++) {
        fbf__free(&s->allocator, s->S[d]);
        fbf__free(&s->allocator, s->Z[d]);
        fbf__free(&s->allocator, s->last_y[d]);
        fbf__free(&s->allocator, s->last_z[d]);
    }
    for (k = 0; k < 7; k++) fbf__free(&s->allocator, s->snap[k]);
    fbf__free(&s->allocator, s->row);
    fbf__free(&s->allocator, s->unit);
    fbf__free(&s->allocator, s->fixed);
    memset(s, 0, sizeof *s);
}

fbf_status fbf__system_hold(fbf__system *s, fbf__system *held)
{
    void *stash = NULL;
    int d, k;
    if (s->solver->stash && s->generation > 0) {
        fbf_status st = s->solver->stash(s, &stash);
        if (st != FBF_OK) return st;
    }
    *held = *s;
    held->stash = stash;
    s->data = NULL;
    s->krylov = NULL;
    s->unit = s->row = NULL;
    s->fixed = NULL;
    for (d = 0; d < 3; d++) {
        s->S[d] = s->Z[d] = NULL;
        held->last_y[d] = held->last_z[d] = NULL; /* CG's guesses stay: they are the body's */
    }
    for (k = 0; k < 7; k++) s->snap[k] = NULL;
    s->factor_current = s->z_pending = 0;
    s->SZ = 0.0;
    return FBF_OK;
}

void fbf__system_take_back(fbf__system *s, fbf__system *held)
{
    const int last_generation = s->last_generation, valid = s->last_valid;
    const long iterations = s->krylov_iterations; /* the step's, for its stats */
    double *guesses[6];
    int d;
    for (d = 0; d < 3; d++) { /* the guesses stay (the body's snapshot restores them) */
        guesses[d] = s->last_y[d], guesses[3 + d] = s->last_z[d];
        s->last_y[d] = s->last_z[d] = NULL;
    }
    if (held->stash) s->solver->unstash(s, held->stash);
    fbf__system_free(s);
    *s = *held;
    s->stash = NULL;
    for (d = 0; d < 3; d++) s->last_y[d] = guesses[d], s->last_z[d] = guesses[3 + d];
    s->last_valid = valid;
    s->last_generation = last_generation;
    s->krylov_iterations = iterations;
    s->krylov_failed = 0;
    memset(held, 0, sizeof *held);
}

void fbf__system_drop(fbf__system *held)
{
    if (held->stash) held->solver->drop_stash(held, held->stash);
    if (held->solver) fbf__system_free(held);
    memset(held, 0, sizeof *held);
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
