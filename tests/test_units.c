/* The second-wave units on small inputs made by hand (issue 19, item 6): the preconditioned
 * conjugate gradients of src/krylov.c on a 5-vertex body's K_d (5 x 5), the dense Cholesky and
 * kernels on matrices whose factors are known by hand, the response-column cache's eviction
 * (src/columns.c), the contact against a linear complementarity problem solved here by
 * enumerating its active sets, and the exact volume (src/volume.c) through the host API. */
#include "helpers.h"
#include "suites.h"

#include "cholesky.h"
#include "columns.h"
#include "dense_kernels.h"
#include "fiberfluid/paper.h"
#include "krylov.h"
#include "solve.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * References written here: a dense solve and the largest entries.
 */

/* Solves a x = rhs (a row-major m x m, destroyed) in place by Gaussian elimination with partial
 * pivoting; 0 when a is singular. */
static int dense_solve(double *a, double *rhs, int m)
{
    int i, j, k, p;
    for (k = 0; k < m; k++) {
        for (p = k, i = k + 1; i < m; i++)
            if (fabs(a[i * m + k]) > fabs(a[p * m + k])) p = i;
        if (a[p * m + k] == 0.0) return 0;
        for (j = 0; j < m && p != k; j++) {
            const double t = a[k * m + j];
            a[k * m + j] = a[p * m + j], a[p * m + j] = t;
        }
        if (p != k) {
            const double t = rhs[k];
            rhs[k] = rhs[p], rhs[p] = t;
        }
        for (i = k + 1; i < m; i++) {
            const double l = a[i * m + k] / a[k * m + k];
            for (j = k; j < m; j++) a[i * m + j] -= l * a[k * m + j];
            rhs[i] -= l * rhs[k];
        }
    }
    for (k = m - 1; k >= 0; k--) {
        double s = rhs[k];
        for (j = k + 1; j < m; j++) s -= a[k * m + j] * rhs[j];
        rhs[k] = s / a[k * m + k];
    }
    return 1;
}

static double max_abs(const double *x, int n)
{
    double m = 0.0;
    int i;
    for (i = 0; i < n; i++) m = fmax(m, fabs(x[i]));
    return m;
}


/* out[0..k-1]: the 0-based indices of the k lowest of z[0], z[stride], ..., z[(count-1) stride],
 * lowest first. */
static void lowest_vertices(const double *z, int stride, int count, int *out, int k)
{
    int q, i, j;
    for (q = 0; q < k; q++) {
        out[q] = -1;
        for (i = 0; i < count; i++) {
            for (j = 0; j < q && out[j] != i; j++) continue;
            if (j == q && (out[q] < 0 || z[i * stride] < z[out[q] * stride])) out[q] = i;
        }
    }
}

/* ---------------------------------------------------------------------------------------------
 * A triangular bipyramid: 5 vertices, 6 faces, not symmetric (the apexes off the axis, the ring
 * uneven), so that its K_d (5 x 5) has distinct eigenvalues; the top apex is fixed.
 */

enum { BIPYRAMID_N = 5 };
static const double bipyramid_positions[3 * BIPYRAMID_N] = {
    0.05, -0.02, 1.3,  /* the top apex (fixed) */
    -0.03, 0.04, -0.8, /* the bottom apex */
    1.0, 0.0, 0.02,   -0.55, 0.9, -0.05, -0.45, -0.85, 0.0};
static const int bipyramid_triangles[18] = {0, 2, 3, 0, 3, 4, 0, 4, 2, 1, 3, 2, 1, 4, 3, 1, 2, 4};

static void paper_geometry(fbf_paper *p)
{
    ck_assert_int_eq(fbf_vector_A(p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(p), FBF_OK);
}

/* The bipyramid's paper arrays, Y = 3 on each axis, gamma = 1, the top apex fixed; cutoff > 0
 * (longer than every fiber) keeps every fiber but makes CG store the nonzeros instead of the
 * dense triangle. */
static void bipyramid_paper(fbf_paper *p, double cutoff)
{
    int d;
    ck_assert_int_eq(fbf_paper_init_mesh(p, BIPYRAMID_N, bipyramid_positions, 6,
                                         bipyramid_triangles, NULL), FBF_OK);
    p->Yx = p->Yy = p->Yz = 3.0;
    p->gamma = 1.0;
    p->FiberCutoff = cutoff;
    for (d = 0; d < 3; d++) p->Fixed[1 + d * BIPYRAMID_N] = 1;
    paper_geometry(p);
}

/* The preconditioner M = I as a solver row (its id only picks CG's storage): CG of src/krylov.c
 * is then plain CG. */
static int identity_data;

static fbf_status identity_factor(fbf__system *s)
{
    s->data = &identity_data;
    return FBF_OK;
}

static fbf_status identity_solve(fbf__system *s, int d, double *x)
{
    (void)s, (void)d, (void)x;
    return FBF_OK;
}

static fbf_status identity_solve_many(fbf__system *s, int d, double *const *x, int m)
{
    (void)s, (void)d, (void)x, (void)m;
    return FBF_OK;
}

static void identity_free(fbf__system *s) { s->data = NULL; }

static const fbf__solver_row identity_row = {FBF_SOLVER_SPARSE, "identity", 0, 1, 0, 1, 0,
                                             {0, 0}, identity_factor, identity_solve,
                                             identity_solve_many, identity_free, NULL,
                                             NULL, NULL, NULL};

/* A system on p (ELIMINATE) whose factor is `row`'s (NULL: BLOCK's) and whose matrix is then
 * made again (fbf__system_update) for CG: the shape in p may have moved in between (move). */
static void cg_system(fbf__system *s, fbf_paper *p, fbf_timings *t, const fbf__solver_row *row,
                      void (*move)(fbf_paper *p))
{
    memset(s, 0, sizeof *s);
    memset(t, 0, sizeof *t);
    ck_assert_int_eq(fbf__system_choose(s, p, NULL, FBF_SOLVER_BLOCK, FBF_BC_ELIMINATE, NULL, 0),
                     FBF_OK);
    if (row) s->solver = row;
    ck_assert_int_eq(fbf__system_factor(s, t), FBF_OK);
    if (move) move(p);
    ck_assert_int_eq(fbf__system_update(s, t), FBF_OK);
    ck_assert_int_eq(s->distinct, 1); /* one K for the three axes */
}

/* K_0 of the system's current matrix, row-major N x N, from its columns (boundary included). */
static void dense_block(fbf__system *s, double *K)
{
    const int N = s->p->NVertex;
    int i, j;
    for (j = 1; j <= N; j++) {
        ck_assert_int_eq(fbf__system_block_column(s, 0, j), FBF_OK);
        for (i = 1; i <= N; i++) K[(i - 1) * N + (j - 1)] = s->row[i];
    }
}

/* The known solutions, one per axis, and their right-hand sides b_d = K x_d into y[d][1..N]. */
static void known_problem(const double *K, double xs[3][BIPYRAMID_N],
                          double y[3][BIPYRAMID_N + 1])
{
    static const double base[BIPYRAMID_N] = {0.3, -1.0, 0.5, 2.0, -0.7};
    int d, i, j;
    for (d = 0; d < 3; d++)
        for (i = 0; i < BIPYRAMID_N; i++) xs[d][i] = base[(i + d) % BIPYRAMID_N] * (1.0 + d);
    for (d = 0; d < 3; d++) {
        y[d][0] = 0.0;
        for (i = 0; i < BIPYRAMID_N; i++) {
            double s = 0.0;
            for (j = 0; j < BIPYRAMID_N; j++) s += K[i * BIPYRAMID_N + j] * xs[d][j];
            y[d][i + 1] = s;
        }
    }
}

/* CG on the three right-hand sides y[d] (in place), at most `bound` iterations. */
static fbf_status cg(fbf__system *s, double y[3][BIPYRAMID_N + 1], const double *const *guess,
                     int bound)
{
    double *const v[3] = {y[0], y[1], y[2]};
    s->refactor_iterations = bound;
    s->krylov_iterations = 0;
    return fbf__krylov_solve_blocks(s, v, guess, 1);
}

/* max over the axes of |y_d - x_d| / |x_d| (y 1-based, x 0-based). */
static double solution_error(double y[3][BIPYRAMID_N + 1], double xs[3][BIPYRAMID_N])
{
    double e = 0.0;
    int d;
    for (d = 0; d < 3; d++)
        e = fmax(e, test_max_diff(y[d] + 1, xs[d], BIPYRAMID_N) / max_abs(xs[d], BIPYRAMID_N));
    return e;
}

/* Plain CG (M = I) on the bipyramid's 5 x 5 K, stored dense (_i 0) and as nonzeros (_i 1):
 * the known solutions to 1e-9, which the dense solve of this file also gives; within at most
 * N + 2 iterations (N in exact arithmetic) and at least 3 (the ring is uneven); with that many
 * as the bound it converges, with one fewer it fails with FBF_E_DIVERGED and krylov_failed. */
START_TEST(pcg_plain_on_bipyramid)
{
    fbf_paper p;
    fbf__system s;
    fbf_timings t;
    double K[BIPYRAMID_N * BIPYRAMID_N], A[BIPYRAMID_N * BIPYRAMID_N], xs[3][BIPYRAMID_N];
    double y[3][BIPYRAMID_N + 1], ref[BIPYRAMID_N];
    int it, i;
    bipyramid_paper(&p, _i ? 100.0 : 0.0);
    cg_system(&s, &p, &t, &identity_row, NULL);
    dense_block(&s, K);
    known_problem(K, xs, y);
    memcpy(A, K, sizeof A);
    for (i = 0; i < BIPYRAMID_N; i++) ref[i] = y[0][i + 1];
    ck_assert(dense_solve(A, ref, BIPYRAMID_N));
    ck_assert_double_le(test_max_diff(ref, xs[0], BIPYRAMID_N),
                        1e-12 * max_abs(xs[0], BIPYRAMID_N));

    ck_assert_int_eq(cg(&s, y, NULL, 100), FBF_OK);
    it = (int)s.krylov_iterations;
    ck_assert_msg(it >= 3 && it <= BIPYRAMID_N + 2, "%d iterations", it);
    ck_assert_double_le(solution_error(y, xs), 1e-9);
    ck_assert_int_eq(s.krylov_failed, 0);

    known_problem(K, xs, y);
    ck_assert_int_eq(cg(&s, y, NULL, it), FBF_OK);
    ck_assert_int_eq(s.krylov_iterations, it);
    known_problem(K, xs, y);
    ck_assert_int_eq(cg(&s, y, NULL, it - 1), FBF_E_DIVERGED);
    ck_assert_int_eq(s.krylov_failed, 1);
    fbf__system_free(&s);
    fbf_paper_free(&p);
}
END_TEST

/* Negative moduli make K negative definite on the free vertices (the fixed apex's row stays the
 * identity's): with M = I the first step length is negative, a breakdown reported as
 * FBF_E_DIVERGED with krylov_failed before any iteration counts, well within the bound. (The
 * nonzeros' storage: the dense one refuses a row that is not positive, FBF_E_BAD_MESH, when it
 * assembles.) */
START_TEST(pcg_breakdown_on_indefinite_matrix)
{
    fbf_paper p;
    fbf__system s;
    fbf_timings t;
    double K[BIPYRAMID_N * BIPYRAMID_N], xs[3][BIPYRAMID_N], y[3][BIPYRAMID_N + 1];
    bipyramid_paper(&p, 100.0);
    p.Yx = p.Yy = p.Yz = -3.0;
    p.gamma = -1.0;
    cg_system(&s, &p, &t, &identity_row, NULL);
    dense_block(&s, K);
    ck_assert_double_lt(K[BIPYRAMID_N + 1], 0.0); /* K[2][2] */
    known_problem(K, xs, y);
    ck_assert_int_eq(cg(&s, y, NULL, 100), FBF_E_DIVERGED);
    ck_assert_int_eq(s.krylov_failed, 1);
    ck_assert_int_eq(s.krylov_iterations, 0);
    fbf__system_free(&s);
    fbf_paper_free(&p);
}
END_TEST

/* The bottom apex pulled down and the ring pushed out by a few 1e-4, by hand: the matrix moves
 * away from the factor's, little enough for the old factor to help (a move of some 1e-2 makes
 * M^-1 K so far from I that CG needs all N iterations, as plain CG does). */
static void stretch(fbf_paper *p)
{
    p->Z[2] -= 3e-4;
    p->X[3] += 2e-4;
    p->Y[4] += 1.5e-4;
    paper_geometry(p);
}

/* Preconditioned by BLOCK's Cholesky factor of the same matrix (M = K): CG converges in 1
 * iteration, to 1e-12, and from the solutions as guesses in 0. */
START_TEST(pcg_preconditioned_by_its_own_factor)
{
    fbf_paper p;
    fbf__system s;
    fbf_timings t;
    double K[BIPYRAMID_N * BIPYRAMID_N], xs[3][BIPYRAMID_N], y[3][BIPYRAMID_N + 1];
    double g[3][BIPYRAMID_N + 1];
    const double *guess[3] = {g[0], g[1], g[2]};
    int d, i;
    bipyramid_paper(&p, 0.0);
    cg_system(&s, &p, &t, NULL, NULL);
    dense_block(&s, K);
    known_problem(K, xs, y);
    ck_assert_int_eq(cg(&s, y, NULL, 100), FBF_OK);
    ck_assert_int_eq(s.krylov_iterations, 1);
    ck_assert_double_le(solution_error(y, xs), 1e-12);
    for (d = 0; d < 3; d++)
        for (g[d][0] = 0.0, i = 0; i < BIPYRAMID_N; i++) g[d][i + 1] = xs[d][i];
    known_problem(K, xs, y);
    ck_assert_int_eq(cg(&s, y, guess, 100), FBF_OK);
    ck_assert_int_eq(s.krylov_iterations, 0);
    fbf__system_free(&s);
    fbf_paper_free(&p);
}
END_TEST

/* CG's iterations on the stretched bipyramid with the factor of `row` (NULL: BLOCK's, of the
 * rest shape), the known solutions reached to 1e-9. */
static int iterations_after_stretch(const fbf__solver_row *row)
{
    fbf_paper p;
    fbf__system s;
    fbf_timings t;
    double K[BIPYRAMID_N * BIPYRAMID_N], xs[3][BIPYRAMID_N], y[3][BIPYRAMID_N + 1];
    int it;
    bipyramid_paper(&p, 0.0);
    cg_system(&s, &p, &t, row, stretch);
    dense_block(&s, K);
    known_problem(K, xs, y);
    ck_assert_int_eq(cg(&s, y, NULL, 100), FBF_OK);
    ck_assert_double_le(solution_error(y, xs), 1e-9);
    it = (int)s.krylov_iterations;
    fbf__system_free(&s);
    fbf_paper_free(&p);
    return it;
}

/* Preconditioned by the factor of the rest shape after the bipyramid moved: at least 2
 * iterations and fewer than plain CG takes on the moved matrix (3 and 5 today). */
START_TEST(pcg_preconditioned_by_an_older_factor)
{
    const int plain = iterations_after_stretch(&identity_row);
    const int old = iterations_after_stretch(NULL);
    ck_assert_msg(old >= 2 && old < plain, "%d iterations preconditioned, %d plain", old, plain);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The dense Cholesky and its kernels on matrices known by hand.
 */

enum { VERSIONS = 3 };

/* A = L L^T with small integers: every operation of the factorization and the solves is exact,
 * so every kernel version must give these numbers to the bit. */
static const double spd3[3][3] = {{4, 12, -16}, {12, 37, -43}, {-16, -43, 98}};
static const double chol3[3][3] = {{2, 0, 0}, {6, 1, 0}, {-8, 5, 3}};

/* spd3 into a 1-based matrix, the strict upper triangle NaN (never read). */
static double **spd3_matrix(int lower_only)
{
    double **a = lower_only ? fbf__lower_alloc(3, NULL) : test_new_matrix(3);
    int i, j;
    ck_assert_ptr_nonnull(a);
    for (i = 1; i <= 3; i++)
        for (j = 1; j <= (lower_only ? i : 3); j++) a[i][j] = j > i ? NAN : spd3[i - 1][j - 1];
    return a;
}

/* Each version (0 automatic, then those this build and CPU have), in the full layout and in
 * fbf__lower_alloc's: L exactly, the upper triangle untouched; A x = b for x = (1, -2, 3) and
 * x = e_1 at once, and alone, exactly. */
START_TEST(cholesky_3x3_by_hand)
{
    int v, lower, i, j, ran = 0;
    for (v = 0; v <= VERSIONS; v++) {
        if (v > 0 && !fbf__dense_kernels_pick(v)) continue;
        for (lower = 0; lower < 2; lower++) {
            double **a = spd3_matrix(lower);
            double b0[4] = {0, -68, -191, 364}, b1[4] = {0, 4, 12, -16}, b2[4];
            double *const b[2] = {b0, b1};
            ck_assert_int_eq(fbf__cholesky_decompose_version(a, 3, v), FBF_OK);
            for (i = 1; i <= 3; i++)
                for (j = 1; j <= i; j++)
                    ck_assert_msg(a[i][j] == chol3[i - 1][j - 1], "v%d L[%d][%d] = %.17g", v, i,
                                  j, a[i][j]);
            for (i = 1; i <= 3 && !lower; i++)
                for (j = i + 1; j <= 3; j++) ck_assert(isnan(a[i][j]));
            memcpy(b2, b0, sizeof b2);
            ck_assert_int_eq(fbf__cholesky_solve_many_version(a, 3, b, 2, v), FBF_OK);
            ck_assert(b0[1] == 1.0 && b0[2] == -2.0 && b0[3] == 3.0);
            ck_assert(b1[1] == 1.0 && b1[2] == 0.0 && b1[3] == 0.0);
            ck_assert_int_eq(fbf__cholesky_solve(a, 3, b2), FBF_OK);
            ck_assert(b2[1] == 1.0 && b2[2] == -2.0 && b2[3] == 3.0);
            fbf_matrix_free(a, NULL);
            ran++;
        }
    }
    ck_assert_int_ge(ran, 4);
}
END_TEST

/* fbf__lower_multiply reads the lower triangle as the symmetric matrix: spd3 (1, -2, 3) and
 * spd3 e_2, exactly; fbf__cholesky_solve_factored undoes it on the factor. */
START_TEST(lower_multiply_and_solve_factored_by_hand)
{
    double **a = spd3_matrix(1), **l = spd3_matrix(1);
    double x0[4] = {0, 1, -2, 3}, x1[4] = {0, 0, 1, 0}, y0[4], y1[4];
    double *const x[2] = {x0, x1}, *const y[2] = {y0, y1};
    fbf__lower_multiply(a, 3, x, y, 2);
    ck_assert(y0[1] == -68 && y0[2] == -191 && y0[3] == 364);
    ck_assert(y1[1] == 12 && y1[2] == 37 && y1[3] == -43);
    ck_assert_int_eq(fbf__cholesky_decompose(l, 3), FBF_OK);
    ck_assert_int_eq(fbf__cholesky_solve_factored(l, 3, y, 2), FBF_OK);
    ck_assert(memcmp(y0 + 1, x0 + 1, 3 * sizeof(double)) == 0);
    ck_assert(memcmp(y1 + 1, x1 + 1, 3 * sizeof(double)) == 0);
    fbf_matrix_free(a, NULL);
    fbf_matrix_free(l, NULL);
}
END_TEST

/* The refusals: indefinite, semidefinite (a zero pivot), a negative diagonal, a NaN, n < 1 and
 * NULL; a solve with a zero or negative diagonal in L or a NaN in b leaves b as it was. */
START_TEST(cholesky_refusals_by_hand)
{
    static const double cases[3][2][2] = {{{1, 2}, {2, 1}}, {{1, 1}, {1, 1}}, {{-1, 0}, {0, 1}}};
    double **a = test_new_matrix(2), b[3] = {0, 1, 2};
    int c;
    for (c = 0; c < 3; c++) {
        a[1][1] = cases[c][0][0], a[2][1] = cases[c][1][0], a[2][2] = cases[c][1][1];
        ck_assert_int_eq(fbf__cholesky_decompose(a, 2), FBF_E_SINGULAR);
    }
    a[1][1] = 4.0, a[2][1] = NAN, a[2][2] = 4.0;
    ck_assert_int_eq(fbf__cholesky_decompose(a, 2), FBF_E_NOT_FINITE);
    ck_assert_int_eq(fbf__cholesky_decompose(a, 0), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cholesky_decompose(NULL, 2), FBF_E_INVALID_ARGUMENT);
    a[1][1] = 2.0, a[2][1] = 1.0, a[2][2] = 0.0; /* a "factor" with a zero pivot */
    ck_assert_int_eq(fbf__cholesky_solve(a, 2, b), FBF_E_SINGULAR);
    a[2][2] = -1.0;
    ck_assert_int_eq(fbf__cholesky_solve(a, 2, b), FBF_E_SINGULAR);
    ck_assert(b[1] == 1.0 && b[2] == 2.0);
    a[2][2] = 1.0;
    b[2] = NAN;
    ck_assert_int_eq(fbf__cholesky_solve(a, 2, b), FBF_E_NOT_FINITE);
    ck_assert(b[1] == 1.0 && isnan(b[2]));
    fbf_matrix_free(a, NULL);
}
END_TEST

/* 1-based 5 x 5: a[i][j] = small integers, so that the kernels' sums are exact. */
static double **int_matrix(void)
{
    double **a = test_new_matrix(5);
    int i, j;
    for (i = 1; i <= 5; i++)
        for (j = 1; j <= 5; j++) a[i][j] = (double)((3 * i + 7 * j) % 11 - 5);
    return a;
}

/* Every row of a equals e's (columns 1..5), to the bit. */
static void assert_same_rows(double *const *a, double *const *e, const char *what, int v)
{
    int i;
    for (i = 1; i <= 5; i++)
        ck_assert_msg(memcmp(a[i] + 1, e[i] + 1, 5 * sizeof(double)) == 0, "v%d %s: row %d", v,
                      what, i);
}

/* fbf__dense_update and fbf__dense_update_lower on rows 3..5, columns 3..5, depth 1..2 (the
 * lower one leaves the upper triangle), against the sums written here. */
static void kernel_updates(const fbf__dense_kernels *kern, int v)
{
    int k, i, j;
    for (k = 0; k < 2; k++) {
        double **a = int_matrix(), **e = int_matrix();
        for (i = 3; i <= 5; i++)
            for (j = 3; j <= (k ? i : 5); j++)
                e[i][j] -= k ? a[i][1] * a[j][1] + a[i][2] * a[j][2]
                             : a[i][1] * a[1][j] + a[i][2] * a[2][j];
        if (k) fbf__dense_update_lower(kern, a, 3, 6, 3, 6, 1, 3);
        else fbf__dense_update(kern, a, 3, 6, 3, 6, 1, 3);
        assert_same_rows(a, e, k ? "update_lower" : "update", v);
        fbf_matrix_free(a, NULL), fbf_matrix_free(e, NULL);
    }
}

/* fbf__dense_trsm_small: rows 1..2 of columns 3..5 by the unit triangle of rows 1..2. */
static void kernel_trsm(const fbf__dense_kernels *kern, int v)
{
    double **a = int_matrix(), **e = int_matrix();
    int j;
    for (j = 3; j <= 5; j++) e[2][j] -= a[2][1] * a[1][j];
    fbf__dense_trsm_small(kern, a, 1, 3, 3, 6);
    assert_same_rows(a, e, "trsm_small", v);
    fbf_matrix_free(a, NULL), fbf_matrix_free(e, NULL);
}

/* fbf__dense_eliminate at column 1 with the panel columns 2..3: column 1 divided by the pivot
 * 4, column 3 updated, column 2 kept (a[1][2] = 0) with its largest magnitude twice: the next
 * pivot is the first of them, row 3. */
static void kernel_eliminate(const fbf__dense_kernels *kern, int v)
{
    double **a = int_matrix(), **e = int_matrix();
    int i, j;
    a[1][1] = e[1][1] = 4.0; /* an inverse that is exact */
    a[1][2] = e[1][2] = 0.0;
    a[3][2] = e[3][2] = 7.0;
    a[5][2] = e[5][2] = -7.0;
    for (i = 2; i <= 5; i++) {
        e[i][1] = a[i][1] / 4.0;
        for (j = 2; j <= 3; j++) e[i][j] -= e[i][1] * a[1][j];
    }
    ck_assert_int_eq(fbf__dense_eliminate(kern, a, 5, 1, 1, 4), 3);
    assert_same_rows(a, e, "eliminate", v);
    fbf_matrix_free(a, NULL), fbf_matrix_free(e, NULL);
}

/* The scans: the largest magnitude, of the lower triangle alone, and a NaN above the diagonal
 * that only the full scan sees. */
static void kernel_scans(const fbf__dense_kernels *kern)
{
    double **a = int_matrix(), amax;
    a[1][5] = -9.0;
    ck_assert_int_eq(fbf__dense_scan(kern, a, 5, &amax), FBF_OK);
    ck_assert(amax == 9.0);
    ck_assert_int_eq(fbf__dense_scan_lower(kern, a, 5, &amax), FBF_OK);
    ck_assert(amax == 5.0);
    a[2][4] = NAN;
    ck_assert_int_eq(fbf__dense_scan_lower(kern, a, 5, &amax), FBF_OK);
    ck_assert_int_eq(fbf__dense_scan(kern, a, 5, &amax), FBF_E_NOT_FINITE);
    fbf_matrix_free(a, NULL);
}

/* The kernels of every version this build and CPU have on int_matrix, every result exact; and
 * fbf__dense_split. */
START_TEST(dense_kernels_by_hand)
{
    int v, ran = 0;
    for (v = 1; v <= VERSIONS; v++) {
        const fbf__dense_kernels *kern = fbf__dense_kernels_pick(v);
        if (!kern) continue;
        kernel_updates(kern, v);
        kernel_trsm(kern, v);
        kernel_eliminate(kern, v);
        kernel_scans(kern);
        ran++;
    }
    ck_assert_int_ge(ran, 1);
    ck_assert_int_eq(fbf__dense_split(40), 16);
    ck_assert_int_eq(fbf__dense_split(20), 8);
    ck_assert_int_eq(fbf__dense_split(9), 4);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The response-column cache (src/columns.c) on a real factor.
 */

/* The 42-vertex icosphere's paper arrays (Y = 3, gamma = 3), its cap z >= 0.8 fixed, factored
 * by BLOCK with ELIMINATE; *lowest gets its three lowest vertices (1-based, free). */
static void sphere_system(fbf_paper *p, fbf__system *s, fbf_timings *t, int lowest[3])
{
    fbf_mesh m;
    int i, d, k;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_eq(fbf_paper_init_mesh(p, m.vertex_count, m.positions, m.triangle_count,
                                         m.triangles, NULL), FBF_OK);
    fbf_mesh_free(&m);
    p->Yx = p->Yy = p->Yz = 3.0;
    p->gamma = 3.0;
    for (i = 1; i <= p->NVertex; i++)
        for (d = 0; d < 3 && p->Z[i] >= 0.8 - 1e-9; d++) p->Fixed[i + d * p->NVertex] = 1;
    paper_geometry(p);
    lowest_vertices(p->Z + 1, 1, p->NVertex, lowest, 3);
    for (k = 0; k < 3; k++) lowest[k]++;
    memset(s, 0, sizeof *s);
    memset(t, 0, sizeof *t);
    ck_assert_int_eq(fbf__system_choose(s, p, NULL, FBF_SOLVER_BLOCK, FBF_BC_ELIMINATE, NULL, 0),
                     FBF_OK);
    ck_assert_int_eq(fbf__system_factor(s, t), FBF_OK);
}

/* v's block equals a fresh fbf__system_unit_responses and three fbf__system_solve calls on the
 * unit loads, bit for bit. */
static void assert_fresh(fbf__system *s, const double *block, int v)
{
    const int n = s->p->n, N = s->p->NVertex;
    double *col[3], *B;
    int d;
    for (d = 0; d < 3; d++) col[d] = test_new_vector(n);
    ck_assert_int_eq(fbf__system_unit_responses(s, v, col), FBF_OK);
    for (d = 0; d < 3; d++) {
        ck_assert_msg(memcmp(block + d * (n + 1) + 1, col[d] + 1, (size_t)n * sizeof(double)) == 0,
                      "vertex %d axis %d: the held column is not a fresh solve's", v, d);
        B = test_new_vector(n);
        B[v + d * N] = 1.0;
        ck_assert_int_eq(fbf__system_solve(s, B, NULL), FBF_OK);
        ck_assert(memcmp(block + d * (n + 1) + 1, B + 1, (size_t)n * sizeof(double)) == 0);
        ck_assert_double_gt(fabs(B[v + d * N]), 0.0);
        free(B);
        free(col[d]);
    }
}

static const double *get(fbf__columns *c, fbf__system *s, int v)
{
    const double *out = NULL;
    ck_assert_int_eq(fbf__columns_get(c, s, NULL, v, &out), FBF_OK);
    ck_assert_ptr_nonnull(out);
    return out;
}

/* Frees the columns (nothing left held or pinned), the system and the paper arrays. */
static void free_columns_system(fbf__columns *c, fbf__system *s, fbf_paper *p)
{
    fbf__columns_free(c, NULL);
    ck_assert_ptr_null(c->block);
    ck_assert_ptr_null(c->pin);
    ck_assert_uint_eq(c->held, 0);
    ck_assert_uint_eq(c->pinned, 0);
    fbf__system_free(s);
    fbf_paper_free(p);
}

/* Room for two vertices' columns, three asked for: the least recently used is evicted (v1, v2,
 * v1 again, then v3 evicts v2; v2 then evicts v1, the older of v1 and v3), held bytes and solves
 * counted; what is held, and what is solved again, equals a fresh solve. */
START_TEST(columns_least_recently_used)
{
    fbf_paper p;
    fbf__system s;
    fbf_timings t;
    fbf__columns c;
    int v[3];
    const double *first;
    size_t one;
    sphere_system(&p, &s, &t, v);
    one = fbf__columns_block_bytes(p.NVertex);
    ck_assert_uint_eq(one, 3 * ((size_t)p.n + 1) * sizeof(double));
    memset(&c, 0, sizeof c);
    c.cap = 2 * one + one / 2;
    first = get(&c, &s, v[0]);
    get(&c, &s, v[1]);
    ck_assert_int_eq(c.solves, 2);
    ck_assert_uint_eq(c.held, 2 * one);
    ck_assert_ptr_eq(get(&c, &s, v[0]), first); /* held: not solved again */
    ck_assert_int_eq(c.solves, 2);
    assert_fresh(&s, first, v[0]);
    get(&c, &s, v[2]);
    ck_assert_int_eq(c.solves, 3);
    ck_assert_uint_eq(c.held, 2 * one);
    ck_assert(fbf__columns_ready(&c, &s, v[0]) && fbf__columns_ready(&c, &s, v[2]));
    ck_assert(!fbf__columns_ready(&c, &s, v[1]));
    ck_assert_ptr_null(c.block[v[1]]);
    assert_fresh(&s, get(&c, &s, v[1]), v[1]); /* solved again, v[0] out */
    ck_assert_int_eq(c.solves, 4);
    ck_assert(!fbf__columns_ready(&c, &s, v[0]) && fbf__columns_ready(&c, &s, v[2]));
    ck_assert_uint_eq(c.held, 2 * one);
    free_columns_system(&c, &s, &p);
}
END_TEST

/* Pinned blocks are beyond the cap and never evicted; two owners pin apart (a block stays while
 * either pins it); a set that replaces the owner's returns the others to the LRU, which evicts
 * down to the cap at once; unpin_all returns them without evicting (the next get does). */
START_TEST(columns_pinned_beyond_the_cap)
{
    fbf_paper p;
    fbf__system s;
    fbf_timings t;
    fbf__columns c;
    int v[3], w, pins[2];
    size_t one;
    sphere_system(&p, &s, &t, v);
    for (w = 1; w == v[0] || w == v[1] || w == v[2]; w++) continue;
    one = fbf__columns_block_bytes(p.NVertex);
    memset(&c, 0, sizeof c);
    c.cap = one + one / 2; /* one unpinned block */
    pins[0] = v[0], pins[1] = v[1];
    ck_assert_int_eq(fbf__columns_pin_set(&c, &s, NULL, FBF__PIN_CONTACT, pins, 2), FBF_OK);
    get(&c, &s, v[0]), get(&c, &s, v[1]), get(&c, &s, v[2]);
    ck_assert_uint_eq(c.held, 3 * one);
    ck_assert_uint_eq(c.pinned, 2 * one);
    get(&c, &s, w); /* evicts v[2], the one unpinned, not the older pinned ones */
    ck_assert(fbf__columns_ready(&c, &s, v[0]) && fbf__columns_ready(&c, &s, v[1]));
    ck_assert(!fbf__columns_ready(&c, &s, v[2]) && fbf__columns_ready(&c, &s, w));
    ck_assert_int_eq(c.solves, 4);
    ck_assert_uint_eq(fbf__columns_unpinned_bytes(&c), one);

    ck_assert_int_eq(fbf__columns_pin_set(&c, &s, NULL, FBF__PIN_HAPTIC, &v[1], 1), FBF_OK);
    ck_assert_int_eq(fbf__columns_pin_set(&c, &s, NULL, FBF__PIN_CONTACT, &v[0], 1), FBF_OK);
    ck_assert(fbf__columns_pinned(&c, FBF__PIN_HAPTIC, v[1]));
    ck_assert(!fbf__columns_pinned(&c, FBF__PIN_CONTACT, v[1]));
    ck_assert(fbf__columns_ready(&c, &s, v[1])); /* the haptic owner keeps it */
    ck_assert_uint_eq(c.pinned, 2 * one);

    ck_assert_int_eq(fbf__columns_pin_set(&c, &s, NULL, FBF__PIN_CONTACT, NULL, 0), FBF_OK);
    ck_assert(!fbf__columns_ready(&c, &s, v[0])); /* back to the LRU, older than w: evicted */
    ck_assert(fbf__columns_ready(&c, &s, w) && fbf__columns_ready(&c, &s, v[1]));
    ck_assert_uint_eq(c.pinned, one);
    fbf__columns_unpin_all(&c, FBF__PIN_HAPTIC);
    ck_assert(!fbf__columns_pinned(&c, FBF__PIN_HAPTIC, v[1]));
    ck_assert_uint_eq(c.pinned, 0);
    ck_assert_uint_eq(c.held, 2 * one); /* over the cap until the next get */
    get(&c, &s, v[2]);
    ck_assert_uint_eq(c.held, one);

    pins[0] = v[2]; /* stale pinned blocks are solved again in place, pins kept */
    ck_assert_int_eq(fbf__columns_pin_set(&c, &s, NULL, FBF__PIN_CONTACT, pins, 1), FBF_OK);
    ck_assert_int_eq(fbf__system_factor(&s, &t), FBF_OK);
    ck_assert(!fbf__columns_ready(&c, &s, v[2]));
    assert_fresh(&s, get(&c, &s, v[2]), v[2]);
    ck_assert(fbf__columns_pinned(&c, FBF__PIN_CONTACT, v[2]));
    ck_assert_uint_eq(c.pinned, one);
    free_columns_system(&c, &s, &p);
}
END_TEST

/* A new factorization makes every block stale (solved again on use, in place, to the same
 * numbers for the same shape), as fbf__columns_forget does; a cap below one block still holds
 * one, the last asked for; a cap lowered under what is held evicts as many as it takes. */
START_TEST(columns_stale_and_tiny_cap)
{
    fbf_paper p;
    fbf__system s;
    fbf_timings t;
    fbf__columns c;
    int v[3];
    const double *held;
    double *copy;
    size_t one;
    sphere_system(&p, &s, &t, v);
    one = fbf__columns_block_bytes(p.NVertex);
    memset(&c, 0, sizeof c);
    c.cap = 10 * one;
    held = get(&c, &s, v[0]);
    copy = malloc(one);
    ck_assert_ptr_nonnull(copy);
    memcpy(copy, held, one);
    ck_assert_int_eq(fbf__system_factor(&s, &t), FBF_OK);
    ck_assert(!fbf__columns_ready(&c, &s, v[0]));
    ck_assert_ptr_eq(get(&c, &s, v[0]), held);
    ck_assert_int_eq(c.solves, 2);
    ck_assert(memcmp(copy, held, one) == 0);
    fbf__columns_forget(&c);
    ck_assert(!fbf__columns_ready(&c, &s, v[0]));
    get(&c, &s, v[0]);
    ck_assert_int_eq(c.solves, 3);
    fbf__columns_free(&c, NULL);

    memset(&c, 0, sizeof c);
    c.cap = 1;
    get(&c, &s, v[0]);
    assert_fresh(&s, get(&c, &s, v[1]), v[1]);
    ck_assert_uint_eq(c.held, one);
    ck_assert(!fbf__columns_ready(&c, &s, v[0]) && fbf__columns_ready(&c, &s, v[1]));
    fbf__columns_free(&c, NULL);

    memset(&c, 0, sizeof c); /* the cap lowered under three blocks: all three go for a fourth */
    c.cap = 10 * one;
    get(&c, &s, v[0]), get(&c, &s, v[1]), get(&c, &s, v[2]);
    ck_assert_uint_eq(c.held, 3 * one);
    c.cap = one + one / 2;
    get(&c, &s, 1);
    ck_assert_uint_eq(c.held, one);
    ck_assert(!c.block[v[0]] && !c.block[v[1]] && !c.block[v[2]] && c.block[1]);
    fbf__columns_free(&c, NULL);
    free(copy);
    fbf__system_free(&s);
    fbf_paper_free(&p);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The contact (src/contact.c, through the host API) against a linear complementarity problem
 * built and solved here, without the library's active set.
 */

enum { LCP_MAX = 6 };

/* Active set `mask` of the LCP  w = q + W lam >= 0, lam >= 0, lam . w = 0  (W row-major k x k):
 * lam_S from W_SS lam_S = -q_S, 0 off S; 1 when lam_S >= 0 and w >= -tol off S (a solution). */
static int lcp_try(const double *W, const double *q, int k, int mask, double tol, double *lam)
{
    double a[LCP_MAX * LCP_MAX], r[LCP_MAX];
    int idx[LCP_MAX], m = 0, i, j;
    for (i = 0; i < k; i++)
        if (mask >> i & 1) idx[m++] = i;
    for (i = 0; i < m; i++) {
        r[i] = -q[idx[i]];
        for (j = 0; j < m; j++) a[i * m + j] = W[idx[i] * k + idx[j]];
    }
    if (m && !dense_solve(a, r, m)) return 0;
    for (i = 0; i < k; i++) lam[i] = 0.0;
    for (i = 0; i < m; i++) {
        if (r[i] < 0.0) return 0;
        lam[idx[i]] = r[i];
    }
    for (i = 0; i < k; i++) {
        double w = q[i];
        for (j = 0; j < k; j++) w += W[i * k + j] * lam[j];
        if (!(mask >> i & 1) && w < -tol) return 0;
    }
    return 1;
}

/* The LCP by enumerating its 2^k active sets: how many solve it, the last one's lam. */
static int lcp_enumerate(const double *W, const double *q, int k, double tol, double *lam)
{
    double trial[LCP_MAX];
    int mask, count = 0;
    for (mask = 0; mask < 1 << k; mask++)
        if (lcp_try(W, q, k, mask, tol, trial)) {
            memcpy(lam, trial, (size_t)k * sizeof *lam);
            count++;
        }
    return count;
}

#define LCP_PLANE (-0.7)
enum { LCP_N = 42 };

/* The paper's A of the 42 icosphere at rest (Y = 3, gamma = 3, the vertices with fixed[i] fixed
 * on every axis) without the fixed rows and columns: the kept unknowns row[0..nf-1] (1-based,
 * the pressure last) and the nf x nf matrix, row-major, allocated. */
static double *reduced_paper_matrix(const fbf_mesh *m, const int *fixed, int *row, int *nf)
{
    fbf_paper p;
    double *a;
    int i, d, r, c;
    ck_assert_int_eq(fbf_paper_init_mesh(&p, LCP_N, m->positions, m->triangle_count,
                                         m->triangles, NULL), FBF_OK);
    p.Yx = p.Yy = p.Yz = 3.0;
    p.gamma = 3.0;
    for (i = 0; i < LCP_N; i++)
        for (d = 0; d < 3; d++) p.Fixed[i + 1 + d * LCP_N] = fixed[i];
    paper_geometry(&p);
    ck_assert_int_eq(fbf_matrix_A(&p), FBF_OK);
    for (*nf = 0, r = 1; r <= p.n; r++)
        if (r == p.n || !fixed[(r - 1) % LCP_N]) row[(*nf)++] = r;
    a = malloc((size_t)*nf * (size_t)*nf * sizeof *a);
    ck_assert_ptr_nonnull(a);
    for (r = 0; r < *nf; r++)
        for (c = 0; c < *nf; c++) a[r * *nf + c] = p.A[row[r]][row[c]];
    fbf_paper_free(&p);
    return a;
}

/* The position in row[0..nf-1] of unknown u_z of vertex v (0-based). */
static int position_of_z(const int *row, int nf, int v)
{
    int r;
    for (r = 0; r < nf && row[r] != v + 1 + 2 * LCP_N; r++) continue;
    ck_assert_int_lt(r, nf);
    return r;
}

/* The 42 icosphere m (cap z >= 0.8 fixed, linear, the paper's volume row, Euler, ELIMINATE, no
 * gravity) pushed up by a plane from z = -1.001 to LCP_PLANE in one increment, through the host
 * API: its displacements and contact forces. */
static void pressed_sphere(const fbf_mesh *m, double *ub, double *fb)
{
    fbf_body_def def = test_sphere_def(m, FBF_MODE_LINEAR);
    fbf_body *b = NULL;
    fbf_tool_def td = fbf_default_tool_def();
    const double pose[3] = {0.0, 0.0, LCP_PLANE}, rot[4] = {0.0, 0.0, 0.0, 1.0};
    int id = -1;
    def.density = 0.0;
    def.volume = FBF_VOLUME_PAPER;
    def.stepping = FBF_STEPPING_EULER;
    def.bc = FBF_BC_ELIMINATE;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, m, 0.8 - 1e-9), FBF_OK);
    td.shape = FBF_TOOL_PLANE;
    td.position[2] = -1.001;
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_set_tool_pose(b, id, pose, rot), FBF_OK);
    ck_assert_msg(fbf_body_step(b, 1) == FBF_OK, "%s", fbf_body_last_error(b));
    ck_assert_int_eq(fbf_body_get_displacements(b, ub), FBF_OK);
    ck_assert_int_eq(fbf_body_get_contact_forces(b, fb), FBF_OK);
    fbf_body_destroy(b);
}

/* The LCP of the candidates cand[0..LCP_MAX-1] from the reduced paper matrix a (nf x nf, the
 * unknowns row[]): col[j] = a^-1 e (a unit load on u_z of cand[j], allocated), W[i][j] = u_z of
 * cand[i] in col[j], q[i] = z of cand[i] - plane. */
static void contact_lcp(const fbf_mesh *m, const double *a, const int *row, int nf,
                        const int *cand, double **col, double *W, double *q)
{
    const size_t bytes = (size_t)nf * (size_t)nf * sizeof(double);
    int pos[LCP_MAX], i, j;
    for (j = 0; j < LCP_MAX; j++) {
        double *copy = malloc(bytes);
        ck_assert_ptr_nonnull(copy);
        memcpy(copy, a, bytes);
        col[j] = calloc((size_t)nf, sizeof *col[j]);
        ck_assert_ptr_nonnull(col[j]);
        pos[j] = position_of_z(row, nf, cand[j]);
        col[j][pos[j]] = 1.0;
        ck_assert(dense_solve(copy, col[j], nf));
        free(copy);
    }
    for (i = 0; i < LCP_MAX; i++) {
        q[i] = m->positions[3 * cand[i] + 2] - LCP_PLANE;
        for (j = 0; j < LCP_MAX; j++) W[i * LCP_MAX + j] = col[j][pos[i]];
    }
}

static int is_candidate(const int *cand, int v)
{
    int j;
    for (j = 0; j < LCP_MAX && cand[j] != v; j++) continue;
    return j < LCP_MAX;
}

/* The body's contact forces are lam at the candidates (along +z, to 1e-9 of the largest) and
 * zero at every other vertex. */
static void assert_forces(const double *fb, const int *cand, const double *lam)
{
    const double lmax = max_abs(lam, LCP_MAX);
    int i;
    ck_assert_double_gt(lmax, 0.0);
    for (i = 0; i < LCP_MAX; i++) {
        const double *f = fb + 3 * cand[i];
        ck_assert_msg(f[0] == 0.0 && f[1] == 0.0, "vertex %d: force (%g %g %g)", cand[i], f[0],
                      f[1], f[2]);
        ck_assert_msg(fabs(f[2] - lam[i]) <= 1e-9 * lmax, "vertex %d: force %.17g, LCP %.17g",
                      cand[i], f[2], lam[i]);
    }
    for (i = 0; i < LCP_N; i++)
        if (!is_candidate(cand, i)) ck_assert(max_abs(fb + 3 * i, 3) == 0.0);
}

/* The body's displacements are u = sum lam_j col_j (to 1e-9 of the largest, over 0.1), and
 * every vertex that is not a candidate ends 1e-6 above the plane or more. */
static void assert_displacements(const fbf_mesh *m, const double *ub, const int *row, int nf,
                                 const int *cand, double *const *col, const double *lam)
{
    double u[3 * LCP_N] = {0}, umax;
    int r, i, j;
    for (r = 0; r < nf - 1; r++) {
        const int v = (row[r] - 1) % LCP_N, d = (row[r] - 1) / LCP_N;
        for (j = 0; j < LCP_MAX; j++) u[3 * v + d] += lam[j] * col[j][r];
    }
    umax = max_abs(u, 3 * LCP_N);
    ck_assert_double_gt(umax, 0.1);
    ck_assert_msg(test_max_diff(u, ub, 3 * LCP_N) <= 1e-9 * umax, "max |u_lcp - u_body| = %g",
                  test_max_diff(u, ub, 3 * LCP_N));
    for (i = 0; i < LCP_N; i++)
        if (!is_candidate(cand, i))
            ck_assert_double_ge(m->positions[3 * i + 2] + u[3 * i + 2], LCP_PLANE + 1e-6);
}

/* The pressed sphere against a reference from the paper layer alone, without the library's
 * active set: the compliance of u_z at the 6 lowest vertices (dense solves of the reduced A),
 * the gaps, and the LCP w = q + W lam by enumeration, which exactly one active set solves (3
 * vertices of the 6 today). The body's contact forces are lam, its displacements the
 * compliance's answer to them. */
START_TEST(contact_equals_enumerated_lcp)
{
    fbf_mesh m = {0};
    double ub[3 * LCP_N], fb[3 * LCP_N], W[LCP_MAX * LCP_MAX], q[LCP_MAX], lam[LCP_MAX];
    double *a, *col[LCP_MAX];
    int fixed[LCP_N], row[3 * LCP_N + 1], cand[LCP_MAX], nf, i, active = 0;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_eq(m.vertex_count, LCP_N);
    pressed_sphere(&m, ub, fb);
    for (i = 0; i < LCP_N; i++) fixed[i] = m.positions[3 * i + 2] >= 0.8 - 1e-9;
    a = reduced_paper_matrix(&m, fixed, row, &nf);
    lowest_vertices(m.positions + 2, 3, LCP_N, cand, LCP_MAX);
    for (i = 0; i < LCP_MAX; i++) ck_assert(!fixed[cand[i]]);
    contact_lcp(&m, a, row, nf, cand, col, W, q);
    ck_assert_int_eq(lcp_enumerate(W, q, LCP_MAX, 1e-12, lam), 1);
    for (i = 0; i < LCP_MAX; i++) active += lam[i] > 0.0;
    ck_assert_msg(active >= 2 && active < LCP_MAX, "%d active", active);
    assert_forces(fb, cand, lam);
    assert_displacements(&m, ub, row, nf, cand, col, lam);
    for (i = 0; i < LCP_MAX; i++) free(col[i]);
    free(a);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The exact volume (src/volume.c) through the host API, on the bipyramid.
 */

/* The enclosed volume of x (0-based xyz) about the origin: sum over the faces of
 * a . (b x c) / 6 (the library sums about vertex 1). */
static double volume_of(const double *x, const int *tri, int T)
{
    double v = 0.0;
    int k;
    for (k = 0; k < T; k++) {
        const double *a = x + 3 * tri[3 * k], *b = x + 3 * tri[3 * k + 1],
                     *c = x + 3 * tri[3 * k + 2];
        v += a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
             a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    return v / 6.0;
}

/* The bipyramid as a body (Y = 3, gamma = 1, the top apex fixed, gravity 4 down) in mode with
 * the volume scheme `volume`; after `increments`, max |u| into *umax and (V - target) / target
 * of the volume by this file (also checked against fbf_body_volume's, to 1e-14). */
static double bipyramid_volume_error(fbf_mode mode, fbf_volume volume, double target_scale,
                                     double *umax)
{
    const double g[3] = {0.0, 0.0, -4.0};
    fbf_body_def def = fbf_default_body_def();
    fbf_body *b = NULL;
    double x[3 * BIPYRAMID_N], u[3 * BIPYRAMID_N], v0, v, target;
    def.vertex_count = BIPYRAMID_N;
    def.positions = bipyramid_positions;
    def.triangle_count = 6;
    def.triangles = bipyramid_triangles;
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 1.0;
    def.mode = mode;
    def.volume = volume;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(b, 0, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    v0 = volume_of(bipyramid_positions, bipyramid_triangles, 6);
    ck_assert_double_gt(v0, 0.5);
    target = target_scale * v0;
    if (target_scale != 1.0) ck_assert_int_eq(fbf_body_set_volume(b, target), FBF_OK);
    ck_assert_msg(fbf_body_step(b, 3) == FBF_OK, "%s", fbf_body_last_error(b));
    ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
    *umax = max_abs(u, 3 * BIPYRAMID_N);
    v = volume_of(x, bipyramid_triangles, 6);
    ck_assert_double_le(fabs(v - fbf_body_volume(b)), 1e-14 * v0);
    fbf_body_destroy(b);
    return (v - target) / target;
}

/* FBF_VOLUME_EXACT, linear (_i 0) and nonlinear (_i 1): after the step the volume is the target
 * (the rest volume, then 1.1 times it) to 1e-13 of it, with the body moved by more than 0.1;
 * the paper's linearised row, on the same body, misses it by more than 1e-6. */
START_TEST(volume_exact_on_bipyramid)
{
    const fbf_mode mode = _i ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR;
    double umax, e;
    e = bipyramid_volume_error(mode, FBF_VOLUME_EXACT, 1.0, &umax);
    ck_assert_double_gt(umax, 0.1);
    ck_assert_msg(fabs(e) <= 1e-13, "V / V0 - 1 = %g", e);
    e = bipyramid_volume_error(mode, FBF_VOLUME_EXACT, 1.1, &umax);
    ck_assert_msg(fabs(e) <= 1e-13, "V / (1.1 V0) - 1 = %g", e);
    e = bipyramid_volume_error(mode, FBF_VOLUME_PAPER, 1.0, &umax);
    ck_assert_msg(fabs(e) > 1e-6, "the paper's row: V / V0 - 1 = %g", e);
}
END_TEST

Suite *units_suite(void)
{
    Suite *s = suite_create("units");
    TCase *krylov = tcase_create("krylov"), *dense = tcase_create("dense");
    TCase *columns = tcase_create("columns"), *contact = tcase_create("contact");
    TCase *volume = tcase_create("volume");
    tcase_add_loop_test(krylov, pcg_plain_on_bipyramid, 0, 2);
    tcase_add_test(krylov, pcg_breakdown_on_indefinite_matrix);
    tcase_add_test(krylov, pcg_preconditioned_by_its_own_factor);
    tcase_add_test(krylov, pcg_preconditioned_by_an_older_factor);
    tcase_add_test(dense, cholesky_3x3_by_hand);
    tcase_add_test(dense, lower_multiply_and_solve_factored_by_hand);
    tcase_add_test(dense, cholesky_refusals_by_hand);
    tcase_add_test(dense, dense_kernels_by_hand);
    tcase_add_test(columns, columns_least_recently_used);
    tcase_add_test(columns, columns_stale_and_tiny_cap);
    tcase_add_test(columns, columns_pinned_beyond_the_cap);
    tcase_add_test(contact, contact_equals_enumerated_lcp);
    tcase_add_loop_test(volume, volume_exact_on_bipyramid, 0, 2);
    suite_add_tcase(s, krylov);
    suite_add_tcase(s, dense);
    suite_add_tcase(s, columns);
    suite_add_tcase(s, contact);
    suite_add_tcase(s, volume);
    return s;
}
