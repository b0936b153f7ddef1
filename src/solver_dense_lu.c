/* FBF_SOLVER_DENSE_LU: the paper's whole (3N+1)^2 system, assembled by fbf_matrix_A into p->A
 * and factored in place by the paper's LU (fbf_lu_decompose); each solve is one
 * fbf_lu_backsubstitute. Its state is the paper's own A and indx: s->data stays NULL. */
#include "solve.h"

#include "assembly.h"
#include "common.h"
#include "timer.h"

/* ELIMINATE on the paper's A: the row and column of each fixed unknown r = i + d N become the
 * identity's. */
static void eliminate_fixed(fbf__system *s)
{
    double **m = s->p->A;
    const int N = s->p->NVertex, n = s->p->n;
    int d, i, j;
    for (d = 0; d < s->p->Dim; d++)
        for (i = 1; i <= N; i++) {
            const int r = i + d * N;
            if (!fbf__system_fixed(s, i, d)) continue;
            for (j = 1; j <= n; j++) m[r][j] = m[j][r] = 0.0;
            m[r][r] = 1.0;
        }
}

static fbf_status factor(fbf__system *s)
{
    double t0 = fbf__seconds();
    fbf_status st = s->elastic_K ? fbf__matrix_A_elastic(s->p, s->elastic_K) : fbf_matrix_A(s->p);
    if (st == FBF_OK && s->bc == FBF_BC_ELIMINATE) eliminate_fixed(s);
    s->timings->assembly += fbf__seconds() - t0;
    t0 = fbf__seconds();
    if (st == FBF_OK) st = fbf_lu_decompose(s->p->A, s->p->n, s->p->indx, NULL);
    s->timings->factor += fbf__seconds() - t0;
    return st;
}

static fbf_status solve(fbf__system *s, int d, double *x)
{
    (void)d;
    return fbf_lu_backsubstitute(s->p->A, s->p->n, s->p->indx, x);
}

static void release(fbf__system *s) { (void)s; }

/* The factor in p->A and p->indx, set aside: fbf_matrix_A allocates a new A on its next call. */
typedef struct paper_factor {
    double **A;
    int *indx;
} paper_factor;

static fbf_status stash(fbf__system *s, void **out)
{
    paper_factor *f = fbf__calloc(&s->allocator, 1, sizeof *f);
    int *indx = fbf__calloc(&s->p->allocator, (size_t)s->p->n + 1, sizeof *indx);
    if (!f || !indx) {
        fbf__free(&s->allocator, f);
        fbf__free(&s->p->allocator, indx);
        return FBF_E_NOMEM;
    }
    f->A = s->p->A;
    f->indx = s->p->indx;
    s->p->A = NULL;
    s->p->indx = indx;
    *out = f;
    return FBF_OK;
}

static void drop_stash(fbf__system *s, void *stashed)
{
    paper_factor *f = stashed;
    if (!f) return;
    fbf_matrix_free(f->A, &s->p->allocator);
    fbf__free(&s->p->allocator, f->indx);
    fbf__free(&s->allocator, f);
}

static void unstash(fbf__system *s, void *stashed)
{
    paper_factor *f = stashed;
    double **A = s->p->A;
    int *indx = s->p->indx;
    if (!f) return;
    s->p->A = f->A; /* the stash's arrays back; the paper's newer ones go with the stash */
    s->p->indx = f->indx;
    f->A = A;
    f->indx = indx;
    drop_stash(s, f);
}

const fbf__solver_row fbf__solver_dense_lu = {FBF_SOLVER_DENSE_LU, "dense_lu", 0, 0, 0, 0, 1,
                                              {0, 0}, factor, solve, fbf__solve_each, release,
                                              NULL, stash, unstash, drop_stash};
