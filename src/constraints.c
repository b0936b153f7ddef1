/* New fixes as constraints on the factor in hand (constraints.h). */
#include "constraints.h"

#include "step_ctx.h"
#include "common.h"
#include "dense_small.h"
#include "rows.h"

#include <math.h>
#include <string.h>

/* The per-row arrays (capacity 0 after). */
static void free_rows(fbf__constraints *c, const fbf_allocator *a)
{
    fbf__free(a, c->unknown), fbf__free(a, c->vertex), fbf__free(a, c->axis);
    fbf__free(a, c->dir), fbf__free(a, c->W), fbf__free(a, c->rhs);
    fbf__free(a, c->z), fbf__free(a, c->mu);
    c->unknown = c->vertex = c->axis = NULL;
    c->dir = c->W = c->rhs = c->z = c->mu = NULL;
    c->capacity = 0;
}

static fbf_status reserve(fbf__constraints *c, const fbf_allocator *a, int m, int N)
{
    int d;
    for (d = 0; d < 3; d++) /* each: a failed allocation leaves the others for the next call */
        if (!c->w[d] && !(c->w[d] = fbf__calloc(a, (size_t)N + 1, sizeof(double))))
            return FBF_E_NOMEM;
    if (m <= c->capacity) return FBF_OK;
    free_rows(c, a);
    c->unknown = fbf__calloc(a, (size_t)m, sizeof(int));
    c->vertex = fbf__calloc(a, (size_t)m, sizeof(int));
    c->axis = fbf__calloc(a, (size_t)m, sizeof(int));
    c->dir = fbf__calloc(a, 3 * (size_t)m, sizeof(double));
    c->W = fbf__calloc(a, (size_t)m * (size_t)m, sizeof(double));
    c->rhs = fbf__calloc(a, (size_t)m, sizeof(double));
    c->z = fbf__calloc(a, (size_t)m, sizeof(double));
    c->mu = fbf__calloc(a, (size_t)m, sizeof(double));
    if (!c->unknown || !c->vertex || !c->axis || !c->dir || !c->W || !c->rhs || !c->z || !c->mu)
        return FBF_E_NOMEM;
    c->capacity = m;
    return FBF_OK;
}

/* The constraints as FIX rows on the factor (src/rows.h). */
static fbf__rows rows_of(const fbf__constraints *c)
{
    fbf__rows r;
    r.k = c->m;
    r.vertex = c->vertex;
    r.dir = c->dir;
    r.axis = c->axis;
    return r;
}

/* The held axes exactly where the constraints put them: w[axis][vertex] = 0 for a direction
 * (u NULL), or u[unknown] = rhs (the prescribed value) for a solution. The solve through W
 * leaves them off by its rounding times W's condition, which an ill-conditioned body (a soft
 * material under a large load) makes visible: a fixed vertex moved by 1e-8 of its position in
 * a step (the API fuzzer's invariant). The refinement in fbf__constraints_apply takes the rest
 * of the body with it first, so what is snapped here is the last rounding. */
static void hold_exactly(const fbf__constraints *c, double *const *w, double *u)
{
    int t;
    for (t = 0; t < c->m; t++) {
        if (w) w[c->axis[t]][c->vertex[t]] = 0.0;
        if (u) u[c->unknown[t]] = c->rhs[t];
    }
}

/* The pressure response with the constraints held (keep_volume's direction), from the rows. */
static fbf_status held_direction(fbf__step_ctx *ctx)
{
    fbf__constraints *c = ctx->constraints;
    const fbf__rows rows = rows_of(c);
    double *load = ctx->predictor, zmu; /* free at the start of a step */
    fbf_status st;
    fbf__rows_pressure(ctx, &rows, c->z);
    zmu = fbf__rows_volume_forces(c->W, c->m, c->z, ctx->sys->SZ, c->mu);
    if (!fbf__is_finite(zmu)) return FBF_E_SINGULAR;
    memset(load, 0, ((size_t)ctx->p->n + 1) * sizeof *load);
    if ((st = fbf__rows_add(ctx, &rows, c->mu, load)) != FBF_OK) return st;
    fbf__rows_direction(ctx, zmu, load, c->w);
    hold_exactly(c, c->w, NULL);
    return FBF_OK;
}

/* W = C H C^T over the unknowns listed, factored, and the held pressure response. */
static fbf_status build(fbf__step_ctx *ctx, int *refactor)
{
    fbf__constraints *c = ctx->constraints;
    const fbf__rows rows = rows_of(c);
    int s, t;
    fbf_status st;
    for (t = 0; t < c->m; t++)
        if ((st = fbf__rows_w_column(ctx, &rows, t, c->W)) != FBF_OK) return st;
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
    return st;
}

/* The m new fixed axes are those W and w were made for, on this factor. */
static int built_for(const fbf__step_ctx *ctx, int m)
{
    const fbf__constraints *c = ctx->constraints;
    int r, t = 0;
    if (c->built_generation == 0 || c->built_generation != ctx->sys->generation ||
        c->built_m != m)
        return 0;
    for (r = 1; r < ctx->p->n && t < m; r++)
        if (ctx->sys->fixed[r] != ctx->p->Fixed[r] && c->unknown[t++] != r) return 0;
    return t == m;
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
    if (built_for(ctx, m)) {
        c->m = m;
        return FBF_OK;
    }
    c->built_generation = 0;
    if ((st = reserve(c, ctx->allocator, m, ctx->N)) != FBF_OK) return st;
    for (r = 1; r < n && c->m < m; r++) {
        int *axis = c->axis + c->m;
        if (ctx->sys->fixed[r] == ctx->p->Fixed[r]) continue;
        c->vertex[c->m] = (r - 1) % ctx->N + 1;
        *axis = (r - 1) / ctx->N;
        c->dir[3 * c->m] = c->dir[3 * c->m + 1] = c->dir[3 * c->m + 2] = 0.0;
        c->dir[3 * c->m + *axis] = 1.0;
        c->unknown[c->m++] = r;
    }
    st = build(ctx, refactor);
    if (st != FBF_OK || *refactor) c->m = 0;
    else c->built_m = m, c->built_generation = ctx->sys->generation, c->builds++;
    return st;
}

fbf_status fbf__constraints_apply(fbf__step_ctx *ctx, double *u, const double *delta)
{
    fbf__constraints *c = ctx->constraints;
    const fbf__rows rows = rows_of(c);
    fbf_status st;
    int t, pass;
    if (c->m == 0) return FBF_OK;
    for (pass = 0; pass < 2; pass++) { /* the solve, and one refinement of its residual */
        for (t = 0; t < c->m; t++)
            c->rhs[t] = (delta ? delta[c->unknown[t]] : 0.0) - u[c->unknown[t]];
        fbf__spd_solve(c->W, c->m, c->rhs, c->rhs);
        if ((st = fbf__rows_add(ctx, &rows, c->rhs, u)) != FBF_OK) return st;
    }
    for (t = 0; t < c->m; t++) c->rhs[t] = delta ? delta[c->unknown[t]] : 0.0;
    hold_exactly(c, NULL, u);
    return FBF_OK;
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
    free_rows(c, a);
    for (d = 0; d < 3; d++) fbf__free(a, c->w[d]);
    memset(c, 0, sizeof *c);
}
