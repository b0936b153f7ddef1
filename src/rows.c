/* The rows held on the factor (rows.h). */
#include "rows.h"

#include "common.h"
#include "dense_small.h"

/* The 3 (n + 1) doubles of v's response columns (src/columns.c). */
static fbf_status columns_of(fbf__step_ctx *ctx, int v, const double **col)
{
    return fbf__columns_get(ctx->columns, ctx->sys, ctx->allocator, v, col);
}

static int axis_of(const fbf__rows *r, int i) { return r->axis ? r->axis[i] : -1; }

fbf_status fbf__rows_w_column(fbf__step_ctx *ctx, const fbf__rows *r, int j, double *W)
{
    const size_t len = (size_t)ctx->p->n + 1;
    const double *col, *dj = r->dir + 3 * j;
    const int aj = axis_of(r, j);
    fbf_status st = columns_of(ctx, r->vertex[j], &col);
    int i, d, e;
    if (st != FBF_OK) return st;
    for (i = 0; i < r->k; i++) {
        const double *di = r->dir + 3 * i;
        const int v = r->vertex[i], ai = axis_of(r, i);
        double w = 0.0;
        if (ai >= 0 && aj >= 0) {
            w = col[(size_t)aj * len + (size_t)(v + ai * ctx->N)];
        } else {
            for (d = 0; d < 3; d++)     /* the push's axis (a plate's normal has one) */
                for (e = 0; dj[d] != 0.0 && e < 3; e++) /* the response's axis at v */
                    if (di[e] != 0.0)
                        w += di[e] * dj[d] * col[d * len + (size_t)(v + e * ctx->N)];
        }
        W[(size_t)i * r->k + j] = w;
    }
    return FBF_OK;
}

fbf_status fbf__rows_add_force(fbf__step_ctx *ctx, int v, const double f[3], double *acc)
{
    const size_t len = (size_t)ctx->p->n + 1;
    const double *col;
    fbf_status st = columns_of(ctx, v, &col);
    size_t i;
    if (st != FBF_OK) return st;
    for (i = 1; i < len; i++)
        acc[i] += f[0] * col[i] + f[1] * col[len + i] + f[2] * col[2 * len + i];
    return FBF_OK;
}

fbf_status fbf__rows_add(fbf__step_ctx *ctx, const fbf__rows *r, const double *x, double *u)
{
    const size_t len = (size_t)ctx->p->n + 1;
    int t, d;
    for (t = 0; t < r->k; t++) {
        const int a = axis_of(r, t);
        fbf_status st;
        if (x[t] == 0.0) continue;
        if (a >= 0) { /* one column */
            const double *col;
            size_t i;
            if ((st = columns_of(ctx, r->vertex[t], &col)) != FBF_OK) return st;
            col += (size_t)a * len;
            for (i = 1; i < len; i++) u[i] += x[t] * col[i];
        } else {
            double f[3];
            for (d = 0; d < 3; d++) f[d] = x[t] * r->dir[3 * t + d];
            if ((st = fbf__rows_add_force(ctx, r->vertex[t], f, u)) != FBF_OK) return st;
        }
    }
    return FBF_OK;
}

void fbf__rows_pressure(const fbf__step_ctx *ctx, const fbf__rows *r, double *z)
{
    int t, d;
    for (t = 0; t < r->k; t++) {
        const int a = axis_of(r, t), v = r->vertex[t];
        if (a >= 0) {
            z[t] = ctx->sys->Z[a][v];
            continue;
        }
        z[t] = 0.0;
        for (d = 0; d < 3; d++) z[t] += r->dir[3 * t + d] * ctx->sys->Z[d][v];
    }
}

double fbf__rows_volume_forces(const double *L, int m, const double *z, double SZ, double *mu)
{
    double zy = 0.0, zmu = 0.0;
    int i;
    fbf__spd_solve(L, m, z, mu); /* y */
    for (i = 0; i < m; i++) zy += z[i] * mu[i];
    if (!(SZ + zy > 0.0)) return NAN;
    for (i = 0; i < m; i++) mu[i] *= -SZ / (SZ + zy);
    for (i = 0; i < m; i++) zmu += z[i] * mu[i];
    return zmu;
}

void fbf__rows_direction(const fbf__step_ctx *ctx, double zmu, const double *load,
                         double *const *w)
{
    const double SZ = ctx->sys->SZ;
    int d, v;
    for (d = 0; d < 3; d++)
        for (v = 1; v <= ctx->N; v++)
            w[d][v] = ctx->sys->Z[d][v] * (1.0 + zmu / SZ) + load[v + d * ctx->N];
}
