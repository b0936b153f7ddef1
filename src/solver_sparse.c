/* FBF_SOLVER_SPARSE: P eliminated (solve.c), the upper triangle of each distinct K_d in CSC
 * (a pair without a fiber is a structural zero) factored by CHOLMOD's supernodal Cholesky
 * (src/sparse.c); its symbolic analysis is kept while the pattern stays. */
#include "solve.h"

#include "common.h"
#include "timer.h"
#include "sparse.h"

/* The CSC of the upper triangle holds N (N + 1) / 2 entries counted by int (CHOLMOD's int
 * interface): at most 65535 vertices. */
enum { MAX_VERTICES = 65535 };

typedef struct sparse_data {
    fbf__sparse_chol *chol[3];
    fbf__csc csc;
} sparse_data;

/* The upper triangle of K_d in CSC. */
static fbf_status csc_upper_block(fbf__system *s, fbf__csc *c, int d)
{
    size_t nz = 0;
    fbf_status st;
    int j;
    const size_t N = (size_t)s->p->NVertex;
    if ((st = fbf__csc_reserve(c, &s->allocator, N * (N + 1) / 2, s->p->NVertex)) != FBF_OK)
        return st;
    for (j = 1; j <= s->p->NVertex; j++) {
        c->colptr[j - 1] = (int)nz;
        if ((st = fbf__system_block_column(s, d, j)) != FBF_OK) return st;
        fbf__csc_append(c, s->row, &nz, 1, j, j, 0);
    }
    c->colptr[s->p->NVertex] = (int)nz;
    return FBF_OK;
}

static fbf_status factor(fbf__system *s)
{
    sparse_data *sd;
    fbf_status st = FBF_OK;
    double t0;
    int d;
    if (!s->data && !(s->data = fbf__calloc(&s->allocator, 1, sizeof(sparse_data))))
        return FBF_E_NOMEM;
    sd = s->data;
    for (d = 0; d < s->distinct && st == FBF_OK; d++) {
        if (!sd->chol[d] && (st = fbf__sparse_chol_create(&s->allocator, &sd->chol[d])) != FBF_OK)
            return st;
        t0 = fbf__seconds();
        st = csc_upper_block(s, &sd->csc, d);
        s->timings->assembly += fbf__seconds() - t0;
        t0 = fbf__seconds();
        if (st == FBF_OK)
            st = fbf__sparse_chol_factor(sd->chol[d], s->p->NVertex, sd->csc.colptr,
                                         sd->csc.rowind, sd->csc.values);
        s->timings->factor += fbf__seconds() - t0;
    }
    return st;
}

static fbf_status solve(fbf__system *s, int d, double *x)
{
    const sparse_data *sd = s->data;
    return fbf__sparse_chol_solve(sd->chol[d], x + 1); /* CHOLMOD is 0-based */
}

static void release(fbf__system *s)
{
    sparse_data *sd = s->data;
    int d;
    if (!sd) return;
    for (d = 0; d < 3; d++) fbf__sparse_chol_destroy(sd->chol[d]);
    fbf__csc_free(&sd->csc, &s->allocator);
    fbf__free(&s->allocator, sd);
    s->data = NULL;
}

const fbf__solver_row fbf__solver_sparse = {FBF_SOLVER_SPARSE, "sparse", 1, 1, MAX_VERTICES,
                                            0, 0, {0, 2}, factor, solve, fbf__solve_each,
                                            release, NULL, NULL, NULL, NULL};
