/* FBF_SOLVER_BLOCK: P eliminated (solve.c), each distinct K_d assembled as its lower triangle
 * (fbf__lower_alloc: N^2/2 doubles) and factored by the dense Cholesky; the solves go through
 * vectors whose element 1 is 64-byte aligned, up to FBF__SOLVE_G at a time per pass over L. */
#include "solve.h"

#include "cholesky.h"
#include "common.h"
#include "timer.h"
#include "dense_kernels.h"

#include <string.h>

/* The Cholesky factors, lower triangles, with the count of the systems that read them (copies
 * of a body share them, fbf_body_clone: read-only; a factorization of a shared one first makes
 * a factor of its own). */
typedef struct block_factor {
    long refs;
    double **K[3];
} block_factor;

typedef struct block_data {
    block_factor *f;
    double *work[FBF__SOLVE_G];    /* [1..N], work[k] + 1 64-byte aligned: this system's own */
    double *work_block;            /* the allocation behind work */
} block_data;

static block_data *data(fbf__system *s) { return s->data; }

/* Drops this system's reference to its factor, freeing it with the last one. */
static void drop_factor(fbf__system *s, block_data *b)
{
    int d;
    if (!b->f || fbf__refcount_add(&b->f->refs, -1) > 0) {
        b->f = NULL;
        return;
    }
    for (d = 0; d < 3; d++) fbf_matrix_free(b->f->K[d], &s->allocator);
    fbf__free(&s->allocator, b->f);
    b->f = NULL;
}

/* A factor this system alone may write: its own, or a new one when it shared it. */
static fbf_status own_factor(fbf__system *s, block_data *b)
{
    if (b->f && fbf__refcount_get(&b->f->refs) == 1) return FBF_OK; /* only this system holds it */
    drop_factor(s, b);
    if (!(b->f = fbf__calloc(&s->allocator, 1, sizeof *b->f))) return FBF_E_NOMEM;
    b->f->refs = 1;
    return FBF_OK;
}

/* The lower triangle of K_d with its boundary conditions, row by row (by symmetry, the
 * columns of fbf__system_block_column). */
static fbf_status assemble(fbf__system *s, int d, double **K)
{
    fbf_status st;
    int i;
    for (i = 1; i <= s->p->NVertex; i++) {
        if ((st = fbf__system_block_column(s, d, i)) != FBF_OK) return st;
        memcpy(K[i] + 1, s->row + 1, (size_t)i * sizeof(double));
    }
    return FBF_OK;
}

static fbf_status factor(fbf__system *s)
{
    block_data *b;
    double t0;
    fbf_status st = FBF_OK;
    int d;
    if (!s->data && !(s->data = fbf__calloc(&s->allocator, 1, sizeof(block_data))))
        return FBF_E_NOMEM;
    b = data(s);
    if ((st = own_factor(s, b)) != FBF_OK) return st;
    for (d = 0; d < s->distinct && st == FBF_OK; d++) {
        double **K = b->f->K[d];
        if (!K && !(K = b->f->K[d] = fbf__lower_alloc(s->p->NVertex, &s->allocator)))
            return FBF_E_NOMEM;
        t0 = fbf__seconds();
        st = assemble(s, d, K);
        s->timings->assembly += fbf__seconds() - t0;
        t0 = fbf__seconds();
        if (st == FBF_OK) st = fbf__cholesky_decompose(K, s->p->NVertex);
        s->timings->factor += fbf__seconds() - t0;
    }
    return st;
}

/* FBF__SOLVE_G work vectors whose element 1 is 64-byte aligned, like the rows of
 * fbf_matrix_alloc: the dense solves run faster on aligned vectors than on B's 8-byte offset
 * blocks (CHANGELOG.md has the measurement). */
static fbf_status work_vectors(fbf__system *s, block_data *b)
{
    const size_t stride = ((size_t)s->p->NVertex + 1 + 7) / 8 * 8;
    size_t shift;
    int k;
    if (b->work_block) return FBF_OK;
    b->work_block = fbf__calloc(&s->allocator, FBF__SOLVE_G * stride + 8, sizeof(double));
    if (!b->work_block) return FBF_E_NOMEM;
    shift = fbf__align64_shift(b->work_block);
    for (k = 0; k < FBF__SOLVE_G; k++) b->work[k] = b->work_block + shift + k * stride;
    return FBF_OK;
}

/* x[k] = K_d^-1 x[k], FBF__SOLVE_G vectors per pass over the factor. (The factor passed
 * fbf__cholesky_decompose, and fbf__system_solve checked B: the unchecked solve.) */
static fbf_status solve_many(fbf__system *s, int d, double *const *x, int m)
{
    block_data *b = data(s);
    const size_t bytes = (size_t)s->p->NVertex * sizeof(double);
    fbf_status st;
    int k0, k;
    if ((st = work_vectors(s, b)) != FBF_OK) return st;
    for (k0 = 0; k0 < m; k0 += FBF__SOLVE_G) {
        const int g = m - k0 < FBF__SOLVE_G ? m - k0 : FBF__SOLVE_G;
        for (k = 0; k < g; k++) memcpy(b->work[k] + 1, x[k0 + k] + 1, bytes);
        st = fbf__cholesky_solve_factored(b->f->K[d], s->p->NVertex, b->work, g);
        if (st != FBF_OK) return st;
        for (k = 0; k < g; k++) memcpy(x[k0 + k] + 1, b->work[k] + 1, bytes);
    }
    return FBF_OK;
}

static fbf_status solve(fbf__system *s, int d, double *x) { return solve_many(s, d, &x, 1); }

static void release(fbf__system *s)
{
    block_data *b = data(s);
    if (!b) return;
    drop_factor(s, b);
    fbf__free(&s->allocator, b->work_block);
    fbf__free(&s->allocator, b);
    s->data = NULL;
}

/* dst reads src's factor (its own work vectors come with its first solve). */
static fbf_status share(fbf__system *dst, const fbf__system *src)
{
    const block_data *from = src->data;
    block_data *b;
    if (!from || !from->f) return FBF_E_UNSUPPORTED;
    if (!(b = dst->data = fbf__calloc(&dst->allocator, 1, sizeof(block_data)))) return FBF_E_NOMEM;
    b->f = from->f;
    fbf__refcount_add(&b->f->refs, 1);
    return FBF_OK;
}

const fbf__solver_row fbf__solver_block = {FBF_SOLVER_BLOCK, "block", 0, 1, 0, 1, 1, {1, 1},
                                           factor, solve, solve_many, release, share,
                                           NULL, NULL, NULL};
