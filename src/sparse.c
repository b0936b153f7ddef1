/* Sparse Cholesky (CHOLMOD) and sparse LU (KLU) behind src/solver.h.
 *
 * Each wrapper object owns its own cholmod_common / klu_common, so there is no global state of
 * ours; SuiteSparse's allocations go through SuiteSparse's own (process-wide) allocator, the
 * wrapper object and its copy of the pattern through the caller's fbf_allocator.
 *
 * Input checks (both kernels): n >= 1, non-NULL arrays, colptr[0] == 0, colptr non-decreasing,
 * row indices in 0..n-1 and strictly increasing within each column (sorted, no duplicates) and,
 * for the Cholesky, in the upper triangle (row <= column); every value finite. A call refused by
 * these checks (FBF_E_INVALID_ARGUMENT, FBF_E_NOT_FINITE) changes nothing: a previous factor
 * still solves. Any other failure of a factor call (FBF_E_SINGULAR, FBF_E_NOMEM) leaves no factor:
 * solve returns FBF_E_INVALID_ARGUMENT until the next successful factor call.
 *
 * CHOLMOD: always supernodal LL' (Common.supernodal = CHOLMOD_SUPERNODAL), AMD ordering only
 * (nmethods = 1: METIS, which CHOLMOD would otherwise try on some matrices, installs process-wide
 * signal handlers on its errors), no printing (print = 0, no error handler), no GPU. The factor
 * of cholmod_analyze is kept with a copy of the pattern; a later call with the same n, colptr and
 * rowind only calls cholmod_factorize (numeric refactorization). Not positive definite is
 * CHOLMOD's own verdict (Common.status == CHOLMOD_NOT_POSDEF or L->minor < n: a pivot <= 0),
 * a column without its diagonal entry, or, as in fbf__cholesky_decompose, a pivot
 * L_jj^2 <= n eps max_j A_jj (a matrix that is singular in exact arithmetic, e.g. a graph
 * Laplacian, leaves a pivot of rounding size that dpotrf accepts).
 *
 * KLU: klu_analyze (default BTF + AMD, row scaling by the row maximum; pivot tolerance 0.1, see
 * FBF__KLU_PIVOT_TOL) once per pattern, then klu_factor; later calls with the same pattern use
 * klu_refactor (the same pivot sequence) and fall back to klu_factor (new pivots, same analysis)
 * when the refactorization reports a zero pivot, fails the singularity test below, or its
 * reciprocal pivot growth (klu_rgrowth) is below 1e-3 times that of the last klu_factor. Singular: Common.status == KLU_SINGULAR (an exact zero
 * pivot, structural or numerical) or klu_rcond (min |U_kk| / max |U_kk| of the row-scaled
 * matrix) <= n eps, the same n eps rule as the dense kernels. */
#include "sparse.h"

#include "common.h"

#ifndef FBF_HAVE_SUITESPARSE
#define FBF_HAVE_SUITESPARSE 0
#endif

#if FBF_HAVE_SUITESPARSE

#include <cholmod.h>
#include <klu.h>

#include <float.h>
#include <math.h>
#include <string.h>

/* KLU's threshold partial pivoting: the diagonal is kept while |a_kk| >= tol max_i |a_ik|. KLU's
 * default 0.001 lets the growth reach 1e5 (backward error 1e-12) on random unsymmetric matrices;
 * 0.1 (UMFPACK's unsymmetric default) keeps it near 1e2 at the cost of a few more off-diagonal
 * pivots. The body's matrices have dominant diagonals and do not notice. */
#define FBF__KLU_PIVOT_TOL 0.1

/* klu_refactor is kept while its reciprocal pivot growth is at least this fraction of the one
 * of the last full klu_factor. */
#define FBF__KLU_REFACTOR_GROWTH 1e-3

/* ---- shared helpers -------------------------------------------------------------------------- */

/* The checks listed at the top of this file. All sizes arrive as int, so they fit the int
 * (32-bit index) versions of CHOLMOD and KLU; arrays of n + 1 or nnz entries that we allocate go
 * through fbf__calloc, which checks count * size. */
static fbf_status check_csc(int n, const int *colptr, const int *rowind, const double *values,
                            int upper)
{
    int j, p;
    if (n < 1 || !colptr || !rowind || !values || colptr[0] != 0) return FBF_E_INVALID_ARGUMENT;
    for (j = 0; j < n; j++) {
        if (colptr[j + 1] < colptr[j]) return FBF_E_INVALID_ARGUMENT;
        for (p = colptr[j]; p < colptr[j + 1]; p++) {
            const int i = rowind[p];
            if (i < 0 || i >= n || (upper && i > j)) return FBF_E_INVALID_ARGUMENT;
            if (p > colptr[j] && i <= rowind[p - 1]) return FBF_E_INVALID_ARGUMENT;
        }
    }
    for (p = 0; p < colptr[n]; p++)
        if (!fbf__is_finite(values[p])) return FBF_E_NOT_FINITE;
    return FBF_OK;
}

static int same_pattern(int n0, const int *colptr0, const int *rowind0, int n, const int *colptr,
                        const int *rowind)
{
    return colptr0 && n0 == n &&
           memcmp(colptr0, colptr, ((size_t)n + 1) * sizeof *colptr) == 0 &&
           memcmp(rowind0, rowind, (size_t)colptr[n] * sizeof *rowind) == 0;
}

/* Copies of the pattern (n + 1 column pointers, nnz row indices) from the allocator. */
static fbf_status copy_pattern(const fbf_allocator *a, int n, const int *colptr, const int *rowind,
                               int **colptr_out, int **rowind_out)
{
    int *cp = fbf__calloc(a, (size_t)n + 1, sizeof *cp);
    int *ri = fbf__calloc(a, (size_t)colptr[n], sizeof *ri);
    if (!cp || !ri) {
        fbf__free(a, cp);
        fbf__free(a, ri);
        return FBF_E_NOMEM;
    }
    memcpy(cp, colptr, ((size_t)n + 1) * sizeof *cp);
    memcpy(ri, rowind, (size_t)colptr[n] * sizeof *ri);
    *colptr_out = cp;
    *rowind_out = ri;
    return FBF_OK;
}

static int all_finite(const double *x, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!fbf__is_finite(x[i])) return 0;
    return 1;
}

/* ---- CHOLMOD --------------------------------------------------------------------------------- */

struct fbf__sparse_chol {
    fbf_allocator allocator;
    cholmod_common c;
    cholmod_factor *L;            /* analysis of (n, colptr, rowind); NULL before the first */
    int n;
    int *colptr, *rowind;         /* copy of the analysed pattern */
    cholmod_dense *B, *X, *Y, *E; /* solve workspace (n-by-1), reused */
    int factored;                 /* L holds the factor of the last successful factor call */
    int analyses;                 /* cholmod_analyze calls that succeeded */
};

static fbf_status chol_status(int status)
{
    switch (status) {
    case CHOLMOD_OK: return FBF_OK;
    case CHOLMOD_NOT_POSDEF: return FBF_E_SINGULAR;
    case CHOLMOD_OUT_OF_MEMORY:
    case CHOLMOD_TOO_LARGE: return FBF_E_NOMEM;
    case CHOLMOD_NOT_INSTALLED:
    case CHOLMOD_GPU_PROBLEM: return FBF_E_UNSUPPORTED;
    default: return status > 0 ? FBF_OK : FBF_E_INVALID_ARGUMENT; /* > 0: warnings (DSMALL) */
    }
}

/* A CHOLMOD header over the stored pattern and the caller's values (read only by CHOLMOD). */
static cholmod_sparse chol_view(const fbf__sparse_chol *s, const double *values)
{
    cholmod_sparse A;
    memset(&A, 0, sizeof A);
    A.nrow = A.ncol = (size_t)s->n;
    A.nzmax = (size_t)s->colptr[s->n];
    A.p = s->colptr;
    A.i = s->rowind;
    A.x = (void *)values;
    A.stype = 1; /* symmetric, upper triangle stored */
    A.itype = CHOLMOD_INT;
    A.xtype = CHOLMOD_REAL;
    A.dtype = CHOLMOD_DOUBLE;
    A.sorted = 1;
    A.packed = 1;
    return A;
}

static void chol_free_workspace(fbf__sparse_chol *s)
{
    cholmod_free_dense(&s->B, &s->c);
    cholmod_free_dense(&s->X, &s->c);
    cholmod_free_dense(&s->Y, &s->c);
    cholmod_free_dense(&s->E, &s->c);
}

fbf_status fbf__sparse_chol_create(const fbf_allocator *a, fbf__sparse_chol **out)
{
    fbf__sparse_chol *s;
    if (!out) return FBF_E_INVALID_ARGUMENT;
    *out = NULL;
    s = fbf__calloc(a, 1, sizeof *s);
    if (!s) return FBF_E_NOMEM;
    s->allocator = fbf__allocator_or_default(a);
    if (!cholmod_start(&s->c)) {
        fbf_allocator al = s->allocator;
        fbf__free(&al, s);
        return FBF_E_NOMEM;
    }
    s->c.print = 0;
    s->c.error_handler = NULL;
    s->c.supernodal = CHOLMOD_SUPERNODAL;
    s->c.nmethods = 1;
    s->c.method[0].ordering = CHOLMOD_AMD;
    s->c.postorder = 1;
    s->c.quick_return_if_not_posdef = 1;
    s->c.useGPU = 0;
    *out = s;
    return FBF_OK;
}

/* Analyses the pattern anew; on failure the previous analysis is kept. */
static fbf_status chol_analyse(fbf__sparse_chol *s, int n, const int *colptr, const int *rowind)
{
    int *cp, *ri, *old_cp = s->colptr, *old_ri = s->rowind;
    const int old_n = s->n;
    cholmod_sparse A;
    cholmod_factor *L;
    fbf_status st = copy_pattern(&s->allocator, n, colptr, rowind, &cp, &ri);
    if (st != FBF_OK) return st;
    s->colptr = cp;
    s->rowind = ri;
    s->n = n;
    A = chol_view(s, NULL);
    A.xtype = CHOLMOD_PATTERN;
    s->c.status = CHOLMOD_OK;
    L = cholmod_analyze(&A, &s->c);
    if (!L) {
        st = chol_status(s->c.status);
        s->colptr = old_cp;
        s->rowind = old_ri;
        s->n = old_n;
        fbf__free(&s->allocator, cp);
        fbf__free(&s->allocator, ri);
        return st == FBF_OK ? FBF_E_NOMEM : st;
    }
    cholmod_free_factor(&s->L, &s->c);
    fbf__free(&s->allocator, old_cp);
    fbf__free(&s->allocator, old_ri);
    s->L = L;
    if (old_n != n) chol_free_workspace(s);
    s->analyses++;
    return FBF_OK;
}

/* The pivots L_jj^2 of the supernodal (or simplicial) factor against n eps max_j A_jj. */
static fbf_status chol_check_pivots(const fbf__sparse_chol *s, const double *values)
{
    const cholmod_factor *L = s->L;
    const double *Lx = L->x;
    const int n = s->n;
    double amax = 0.0, tol;
    int j;

    for (j = 0; j < n; j++) /* the diagonal is the last entry of each (sorted, upper) column */
        amax = fmax(amax, fabs(values[s->colptr[j + 1] - 1]));
    tol = (double)n * DBL_EPSILON * amax;
    if (L->is_super) {
        const int *super = L->super, *pi = L->pi, *px = L->px;
        size_t k;
        for (k = 0; k < L->nsuper; k++) {
            const int nscol = super[k + 1] - super[k], nsrow = pi[k + 1] - pi[k];
            int jj;
            for (jj = 0; jj < nscol; jj++) {
                const double l = Lx[px[k] + jj * nsrow + jj];
                if (!fbf__is_finite(l)) return FBF_E_NOT_FINITE;
                if (!(l * l > tol)) return FBF_E_SINGULAR;
            }
        }
    } else {
        const int *Lp = L->p;
        for (j = 0; j < n; j++) {
            const double d = Lx[Lp[j]], pivot = L->is_ll ? d * d : d;
            if (!fbf__is_finite(d)) return FBF_E_NOT_FINITE;
            if (!(pivot > tol)) return FBF_E_SINGULAR;
        }
    }
    return FBF_OK;
}

fbf_status fbf__sparse_chol_factor(fbf__sparse_chol *s, int n, const int *colptr,
                                   const int *rowind, const double *values)
{
    cholmod_sparse A;
    fbf_status st;
    int j;

    if (!s) return FBF_E_INVALID_ARGUMENT;
    st = check_csc(n, colptr, rowind, values, 1);
    if (st != FBF_OK) return st;
    s->factored = 0;
    for (j = 0; j < n; j++) /* A_jj = 0: not positive definite */
        if (colptr[j + 1] == colptr[j] || rowind[colptr[j + 1] - 1] != j) return FBF_E_SINGULAR;
    if (!s->L || !same_pattern(s->n, s->colptr, s->rowind, n, colptr, rowind)) {
        st = chol_analyse(s, n, colptr, rowind);
        if (st != FBF_OK) return st;
    }
    A = chol_view(s, values);
    s->c.status = CHOLMOD_OK;
    if (!cholmod_factorize(&A, s->L, &s->c)) {
        st = chol_status(s->c.status);
        return st == FBF_OK ? FBF_E_NOMEM : st;
    }
    if (s->c.status == CHOLMOD_NOT_POSDEF || s->L->minor < (size_t)n) return FBF_E_SINGULAR;
    st = chol_status(s->c.status);
    if (st != FBF_OK) return st;
    st = chol_check_pivots(s, values);
    if (st != FBF_OK) return st;
    s->factored = 1;
    return FBF_OK;
}

fbf_status fbf__sparse_chol_solve(fbf__sparse_chol *s, double *b)
{
    const double *x;
    size_t bytes;
    if (!s || !b || !s->factored) return FBF_E_INVALID_ARGUMENT;
    if (!all_finite(b, s->n)) return FBF_E_NOT_FINITE;
    bytes = (size_t)s->n * sizeof *b;
    if (!s->B) {
        s->c.status = CHOLMOD_OK;
        s->B = cholmod_allocate_dense((size_t)s->n, 1, (size_t)s->n, CHOLMOD_REAL, &s->c);
        if (!s->B) return FBF_E_NOMEM;
    }
    memcpy(s->B->x, b, bytes);
    s->c.status = CHOLMOD_OK;
    if (!cholmod_solve2(CHOLMOD_A, s->L, s->B, NULL, &s->X, NULL, &s->Y, &s->E, &s->c)) {
        fbf_status st = chol_status(s->c.status);
        return st == FBF_OK ? FBF_E_NOMEM : st;
    }
    x = s->X->x;
    if (!all_finite(x, s->n)) return FBF_E_NOT_FINITE;
    memcpy(b, x, bytes);
    return FBF_OK;
}

void fbf__sparse_chol_destroy(fbf__sparse_chol *s)
{
    fbf_allocator al;
    if (!s) return;
    al = s->allocator;
    cholmod_free_factor(&s->L, &s->c);
    chol_free_workspace(s);
    cholmod_finish(&s->c);
    fbf__free(&al, s->colptr);
    fbf__free(&al, s->rowind);
    fbf__free(&al, s);
}

int fbf__sparse_chol_analyses(const fbf__sparse_chol *s) { return s ? s->analyses : 0; }

/* ---- KLU ------------------------------------------------------------------------------------- */

struct fbf__sparse_lu {
    fbf_allocator allocator;
    klu_common c;
    klu_symbolic *sym;    /* analysis of (n, colptr, rowind); NULL before the first */
    klu_numeric *num;     /* factor of the last successful factor call, NULL otherwise */
    int n;
    int *colptr, *rowind; /* copy of the analysed pattern */
    double ref_rgrowth;   /* klu_rgrowth after the last klu_factor */
    int analyses;         /* klu_analyze calls that succeeded */
    int full_factors;     /* klu_factor calls that succeeded (the others were klu_refactor) */
};

static fbf_status klu_to_status(int status)
{
    switch (status) {
    case KLU_OK: return FBF_OK;
    case KLU_SINGULAR: return FBF_E_SINGULAR;
    case KLU_OUT_OF_MEMORY:
    case KLU_TOO_LARGE: return FBF_E_NOMEM;
    default: return FBF_E_INVALID_ARGUMENT;
    }
}

fbf_status fbf__sparse_lu_create(const fbf_allocator *a, fbf__sparse_lu **out)
{
    fbf__sparse_lu *s;
    if (!out) return FBF_E_INVALID_ARGUMENT;
    *out = NULL;
    s = fbf__calloc(a, 1, sizeof *s);
    if (!s) return FBF_E_NOMEM;
    s->allocator = fbf__allocator_or_default(a);
    if (!klu_defaults(&s->c)) {
        fbf_allocator al = s->allocator;
        fbf__free(&al, s);
        return FBF_E_INVALID_ARGUMENT;
    }
    s->c.tol = FBF__KLU_PIVOT_TOL;
    *out = s;
    return FBF_OK;
}

/* Analyses the pattern anew; on failure the previous analysis is kept. */
static fbf_status lu_analyse(fbf__sparse_lu *s, int n, const int *colptr, const int *rowind)
{
    int *cp, *ri;
    klu_symbolic *sym;
    fbf_status st = copy_pattern(&s->allocator, n, colptr, rowind, &cp, &ri);
    if (st != FBF_OK) return st;
    s->c.status = KLU_OK;
    sym = klu_analyze(n, cp, ri, &s->c);
    if (!sym) {
        st = klu_to_status(s->c.status);
        fbf__free(&s->allocator, cp);
        fbf__free(&s->allocator, ri);
        return st == FBF_OK ? FBF_E_NOMEM : st;
    }
    klu_free_numeric(&s->num, &s->c);
    klu_free_symbolic(&s->sym, &s->c);
    fbf__free(&s->allocator, s->colptr);
    fbf__free(&s->allocator, s->rowind);
    s->sym = sym;
    s->colptr = cp;
    s->rowind = ri;
    s->n = n;
    s->analyses++;
    return FBF_OK;
}

/* min |U_kk| / max |U_kk| > n eps. */
static int lu_pivots_ok(fbf__sparse_lu *s)
{
    if (!klu_rcond(s->sym, s->num, &s->c)) return 0;
    return s->c.rcond > (double)s->n * DBL_EPSILON;
}

/* Reciprocal pivot growth of the current factor, 0 when it cannot be computed. */
static double lu_rgrowth(fbf__sparse_lu *s, double *values)
{
    if (!klu_rgrowth(s->colptr, s->rowind, values, s->sym, s->num, &s->c)) return 0.0;
    return s->c.rgrowth;
}

fbf_status fbf__sparse_lu_factor(fbf__sparse_lu *s, int n, const int *colptr, const int *rowind,
                                 const double *values)
{
    double *x = (double *)values; /* KLU's prototypes are not const; it only reads them */
    fbf_status st;

    if (!s) return FBF_E_INVALID_ARGUMENT;
    st = check_csc(n, colptr, rowind, values, 0);
    if (st != FBF_OK) return st;
    if (!s->sym || !same_pattern(s->n, s->colptr, s->rowind, n, colptr, rowind)) {
        klu_free_numeric(&s->num, &s->c);
        st = lu_analyse(s, n, colptr, rowind);
        if (st != FBF_OK) return st;
    }
    if (s->num) {
        s->c.status = KLU_OK;
        if (klu_refactor(s->colptr, s->rowind, x, s->sym, s->num, &s->c) &&
            s->c.status == KLU_OK && lu_pivots_ok(s) &&
            lu_rgrowth(s, x) >= FBF__KLU_REFACTOR_GROWTH * s->ref_rgrowth)
            return FBF_OK;
        st = klu_to_status(s->c.status);
        klu_free_numeric(&s->num, &s->c);
        if (st == FBF_E_NOMEM) return st;
    }
    s->c.status = KLU_OK;
    s->num = klu_factor(s->colptr, s->rowind, x, s->sym, &s->c);
    if (!s->num || s->c.status != KLU_OK) {
        st = klu_to_status(s->c.status);
        klu_free_numeric(&s->num, &s->c);
        return st == FBF_OK ? FBF_E_NOMEM : st;
    }
    if (!lu_pivots_ok(s)) {
        klu_free_numeric(&s->num, &s->c);
        return FBF_E_SINGULAR;
    }
    s->ref_rgrowth = lu_rgrowth(s, x);
    s->full_factors++;
    return FBF_OK;
}

fbf_status fbf__sparse_lu_solve(fbf__sparse_lu *s, double *b)
{
    if (!s || !b || !s->num) return FBF_E_INVALID_ARGUMENT;
    if (!all_finite(b, s->n)) return FBF_E_NOT_FINITE;
    s->c.status = KLU_OK;
    if (!klu_solve(s->sym, s->num, s->n, 1, b, &s->c)) {
        fbf_status st = klu_to_status(s->c.status);
        return st == FBF_OK ? FBF_E_INVALID_ARGUMENT : st;
    }
    return all_finite(b, s->n) ? FBF_OK : FBF_E_NOT_FINITE;
}

void fbf__sparse_lu_destroy(fbf__sparse_lu *s)
{
    fbf_allocator al;
    if (!s) return;
    al = s->allocator;
    klu_free_numeric(&s->num, &s->c);
    klu_free_symbolic(&s->sym, &s->c);
    fbf__free(&al, s->colptr);
    fbf__free(&al, s->rowind);
    fbf__free(&al, s);
}

int fbf__sparse_lu_analyses(const fbf__sparse_lu *s) { return s ? s->analyses : 0; }
int fbf__sparse_lu_full_factors(const fbf__sparse_lu *s) { return s ? s->full_factors : 0; }

#else /* !FBF_HAVE_SUITESPARSE: every create is refused */

fbf_status fbf__sparse_chol_create(const fbf_allocator *a, fbf__sparse_chol **out)
{
    (void)a;
    if (out) *out = NULL;
    return FBF_E_UNSUPPORTED;
}

fbf_status fbf__sparse_chol_factor(fbf__sparse_chol *s, int n, const int *colptr,
                                   const int *rowind, const double *values)
{
    (void)s, (void)n, (void)colptr, (void)rowind, (void)values;
    return FBF_E_UNSUPPORTED;
}

fbf_status fbf__sparse_chol_solve(fbf__sparse_chol *s, double *b)
{
    (void)s, (void)b;
    return FBF_E_UNSUPPORTED;
}

void fbf__sparse_chol_destroy(fbf__sparse_chol *s) { (void)s; }

int fbf__sparse_chol_analyses(const fbf__sparse_chol *s)
{
    (void)s;
    return 0;
}

fbf_status fbf__sparse_lu_create(const fbf_allocator *a, fbf__sparse_lu **out)
{
    (void)a;
    if (out) *out = NULL;
    return FBF_E_UNSUPPORTED;
}

fbf_status fbf__sparse_lu_factor(fbf__sparse_lu *s, int n, const int *colptr, const int *rowind,
                                 const double *values)
{
    (void)s, (void)n, (void)colptr, (void)rowind, (void)values;
    return FBF_E_UNSUPPORTED;
}

fbf_status fbf__sparse_lu_solve(fbf__sparse_lu *s, double *b)
{
    (void)s, (void)b;
    return FBF_E_UNSUPPORTED;
}

void fbf__sparse_lu_destroy(fbf__sparse_lu *s) { (void)s; }

int fbf__sparse_lu_analyses(const fbf__sparse_lu *s)
{
    (void)s;
    return 0;
}

int fbf__sparse_lu_full_factors(const fbf__sparse_lu *s)
{
    (void)s;
    return 0;
}

#endif /* FBF_HAVE_SUITESPARSE */
