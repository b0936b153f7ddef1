/* New fixes as constraints on the factor in hand (constraints.h). */
#include "constraints.h"

#include "step_ctx.h"
#include "common.h"
#include "dense_small.h"

#include <math.h>
#include <string.h>

static fbf_status reserve(fbf__constraints *c, const fbf_allocator *a, int m, int N)
{
    int d;
    for (d = 0; d < 3; d++) /* each: a failed allocation leaves the others for the next call */
        if (!c->w[d] && !(c->w[d] = fbf__calloc(a, (size_t)N + 1, sizeof(double))))
            return FBF_E_NOMEM;
    if (m <= c->capacity) return FBF_OK;
    fbf__free(a, c->unknown), fbf__free(a, c->W), fbf__free(a, c->rhs);
    c->capacity = 0;
    c->unknown = fbf__calloc(a, (size_t)m, sizeof(int));
    c->W = fbf__calloc(a, (size_t)m * (size_t)m, sizeof(double));
    c->rhs = fbf__calloc(a, (size_t)m, sizeof(double));
    if (!c->unknown || !c->W || !c->rhs) return FBF_E_NOMEM;
    c->capacity = m;
    return FBF_OK;
}

/* The column of unknown r = v + d N (1-based) in its vertex's block. */
static fbf_status column(fbf__step_ctx *ctx, int r, const double **col)
{
    const int v = (r - 1) % ctx->N + 1, d = (r - 1) / ctx->N;
    const double *block;
    fbf_status st = fbf__columns_get(ctx->columns, ctx->sys, ctx->allocator, v, &block);
    if (st == FBF_OK) *col = block + (size_t)d * ((size_t)ctx->p->n + 1);
    return st;
}

/* u[1..n] += sum_t x_t (column of unknown t). */
static fbf_status add_columns(fbf__step_ctx *ctx, const double *x, double *u)
{
    const fbf__constraints *c = ctx->constraints;
    int t, i;
    for (t = 0; t < c->m; t++) {
        const double *col;
        fbf_status st = column(ctx, c->unknown[t], &col);
        if (st != FBF_OK) return st;
        for (i = 1; i <= ctx->p->n; i++) u[i] += x[t] * col[i];
    }
    return FBF_OK;
}

/* w = (Z + H C^T mu) / (1 + P_mu), mu = -W^-1 C Z: a uniform pressure with the constraints
 * held, scaled back to a unit pressure increment (keep_volume adds its step to P). */
static fbf_status held_direction(fbf__step_ctx *ctx)
{
    fbf__constraints *c = ctx->constraints;
    const int N = ctx->N, n = ctx->p->n;
    double *u = ctx->predictor; /* free at the start of a step */
    int d, i, t;
    fbf_status st;
    memset(u, 0, ((size_t)n + 1) * sizeof *u);
    for (d = 0; d < 3; d++) memcpy(u + 1 + d * N, ctx->sys->Z[d] + 1, (size_t)N * sizeof *u);
    u[n] = 1.0;
    for (t = 0; t < c->m; t++) c->rhs[t] = -u[c->unknown[t]];
    fbf__spd_solve(c->W, c->m, c->rhs, c->rhs);
    if ((st = add_columns(ctx, c->rhs, u)) != FBF_OK) return st;
    if (!(u[n] > 0.0)) return FBF_E_SINGULAR;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= N; i++) c->w[d][i] = u[i + d * N] / u[n];
    return FBF_OK;
}

/* W = C H C^T over the unknowns listed, factored, and the held pressure response. */
static fbf_status build(fbf__step_ctx *ctx, int *refactor)
{
    fbf__constraints *c = ctx->constraints;
    int s, t;
    fbf_status st;
    for (t = 0; t < c->m; t++) {
        const double *col;
        if ((st = column(ctx, c->unknown[t], &col)) != FBF_OK) return st;
        for (s = 0; s < c->m; s++) c->W[s * c->m + t] = col[c->unknown[s]];
    }
    for (s = 0; s < c->m; s++) /* symmetric to rounding: use its mean */
        for (t = 0; t < s; t++)
            c->W[s * c->m + t] = c->W[t * c->m + s] =
                0.5 * (c->W[s * c->m + t] + c->W[t * c->m + s]);
    if (!fbf__spd_factor(c->W, c->m, c->W, 0.0)) { /* in place */
        *refactor = 1;
        return FBF_OK;
    }
    if ((st = held_direction(ctx)) == FBF_E_SINGULAR) {
        *refactor = 1;
        return FBF_OK;
    }
    c->generation = ctx->sys->generation;
    return st;
}

fbf_status fbf__constraints_hold(fbf__step_ctx *ctx, int m, int *refactor)
{
    fbf__constraints *c = ctx->constraints;
    const int n = ctx->p->n;
    int r;
    fbf_status st;
    *refactor = 0;
    c->m = 0;
    if (m == 0) return FBF_OK;
    if ((st = reserve(c, ctx->allocator, m, ctx->N)) != FBF_OK) return st;
    for (r = 1; r < n && c->m < m; r++)
        if (ctx->sys->fixed[r] != ctx->p->Fixed[r]) c->unknown[c->m++] = r;
    st = build(ctx, refactor);
    if (st != FBF_OK || *refactor) c->m = 0;
    return st;
}

fbf_status fbf__constraints_apply(fbf__step_ctx *ctx, double *u, const double *delta)
{
    fbf__constraints *c = ctx->constraints;
    int t;
    if (c->m == 0) return FBF_OK;
    for (t = 0; t < c->m; t++) c->rhs[t] = (delta ? delta[c->unknown[t]] : 0.0) - u[c->unknown[t]];
    fbf__spd_solve(c->W, c->m, c->rhs, c->rhs);
    return add_columns(ctx, c->rhs, u);
}

void fbf__constraints_drop_loads(fbf__step_ctx *ctx, double *B)
{
    int t;
    for (t = 0; t < ctx->constraints->m; t++) B[ctx->constraints->unknown[t]] = 0.0;
}

double **fbf__constraints_direction(fbf__step_ctx *ctx)
{
    return ctx->constraints->m ? ctx->constraints->w : ctx->sys->Z;
}

void fbf__constraints_free(fbf__constraints *c, const fbf_allocator *a)
{
    int d;
    fbf__free(a, c->unknown), fbf__free(a, c->W), fbf__free(a, c->rhs);
    for (d = 0; d < 3; d++) fbf__free(a, c->w[d]);
    memset(c, 0, sizeof *c);
}
