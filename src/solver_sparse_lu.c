/* FBF_SOLVER_SPARSE_LU: the paper's whole system (Eq. 3-5) in CSC, factored by KLU
 * (src/sparse.c); its analysis is kept while the pattern stays (klu_refactor). */
#include "solve.h"

#include "common.h"
#include "timer.h"
#include "sparse.h"

/* The CSC of the whole system holds up to 3 N^2 + 6 N + 1 entries counted by int (KLU's int
 * interface): at most 26753 vertices. */
enum { MAX_VERTICES = 26753 };

typedef struct sparse_lu_data {
    fbf__sparse_lu *klu;
    fbf__csc csc;
} sparse_lu_data;

/* Block columns from K_d, the volume row S_d, the pressure column -S_d. */
static fbf_status csc_full(fbf__system *s, fbf__csc *c)
{
    const int N = s->p->NVertex, n = s->p->n, D = s->p->Dim;
    size_t nz = 0;
    fbf_status st;
    int d, i, j;
    st = fbf__csc_reserve(c, &s->allocator, (size_t)D * N * N + 2 * (size_t)D * N + 1, n);
    if (st != FBF_OK) return st;
    for (d = 0; d < D; d++)
        for (j = 1; j <= N; j++) {
            c->colptr[j - 1 + d * N] = (int)nz;
            if ((st = fbf__system_block_column(s, d, j)) != FBF_OK) return st;
            fbf__csc_append(c, s->row, &nz, 1, N, j, d * N);
            if (s->S[d][j] != 0.0) {
                c->rowind[nz] = n - 1;
                c->values[nz++] = s->S[d][j];
            }
        }
    c->colptr[n - 1] = (int)nz;
    for (d = 0; d < D; d++)
        for (i = 1; i <= N; i++) {
            if (s->S[d][i] == 0.0 || (s->bc == FBF_BC_ELIMINATE && fbf__system_fixed(s, i, d)))
                continue;
            c->rowind[nz] = i - 1 + d * N;
            c->values[nz++] = -s->S[d][i];
        }
    c->colptr[n] = (int)nz;
    return FBF_OK;
}

static fbf_status factor(fbf__system *s)
{
    sparse_lu_data *sd;
    fbf_status st = FBF_OK;
    double t0;
    if (!s->data && !(s->data = fbf__calloc(&s->allocator, 1, sizeof(sparse_lu_data))))
        return FBF_E_NOMEM;
    sd = s->data;
    if (!sd->klu && (st = fbf__sparse_lu_create(&s->allocator, &sd->klu)) != FBF_OK) return st;
    t0 = fbf__seconds();
    st = csc_full(s, &sd->csc);
    s->timings->assembly += fbf__seconds() - t0;
    t0 = fbf__seconds();
    if (st == FBF_OK)
        st = fbf__sparse_lu_factor(sd->klu, s->p->n, sd->csc.colptr, sd->csc.rowind,
                                   sd->csc.values);
    s->timings->factor += fbf__seconds() - t0;
    return st;
}

static fbf_status solve(fbf__system *s, int d, double *x)
{
    const sparse_lu_data *sd = s->data;
    (void)d;
    return fbf__sparse_lu_solve(sd->klu, x + 1); /* KLU is 0-based */
}

static void release(fbf__system *s)
{
    sparse_lu_data *sd = s->data;
    if (!sd) return;
    fbf__sparse_lu_destroy(sd->klu);
    fbf__csc_free(&sd->csc, &s->allocator);
    fbf__free(&s->allocator, sd);
    s->data = NULL;
}

const fbf__solver_row fbf__solver_sparse_lu = {FBF_SOLVER_SPARSE_LU, "sparse_lu", 1, 0,
                                               MAX_VERTICES, 0, 0, {0, 0}, factor, solve,
                                               fbf__solve_each, release, NULL, NULL, NULL,
                                               NULL};
