/* Reactions: the force each fixed axis exerts on its support (fiberfluid.h,
 * fbf_body_get_reactions). At a fixed axis the increment's equation K du - dP S = dB + dF_c
 * does not hold: the support supplies the difference. Summed over the increments, and with the
 * contact forces, the applied forces and the hydrostatic loads, they balance: the rows of each
 * K_d sum to zero (a graph Laplacian) and so do the S_i of a closed surface.
 *
 * Nonlinear mode sums them increment by increment (each has its matrix). Linear mode's matrix
 * is the rest shape's for good, so the sum of K du is K of the sum: it keeps the loads' sum at
 * the fixed axes (O(N) an increment) and takes K u once, when they are read or the fixed set
 * changes (O(fixed axes x N)); an increment costs no stiffness row. */
#include "reactions.h"

#include "common.h"

#include <string.h>

/* The loads and contact-force change of the increment at the fixed axes. */
static double load_at(const fbf__step_ctx *ctx, int i, int d)
{
    double r = ctx->rhs[i + d * ctx->N];
    if (ctx->now->contact_force)
        r += ctx->contact->pending[3 * (i - 1) + d] - ctx->now->contact_force[3 * (i - 1) + d];
    return r;
}

/* The elastic model's stiffness couples the axes: its rows span all 3N unknowns. */
static int coupled(const fbf__step_ctx *ctx) { return ctx->sys->elastic_K != NULL; }

/* Row i of K_d of the factored matrix's geometry into ctx->row (the fiber model: [1..N], kept
 * for the next axis of the same vertex when the moduli agree, the rows differing only by Y_d:
 * Eq. 6-7; the elastic model: its coupled row, [1..3N]). *cached: the vertex of ctx->row (0:
 * none). */
static fbf_status stiffness_row(fbf__step_ctx *ctx, int i, int d, int *cached)
{
    const double Y[3] = {ctx->p->Yx, ctx->p->Yy, ctx->p->Yz};
    fbf_status st;
    if (coupled(ctx)) return fbf__system_coupled_row(ctx->sys, i, d, ctx->row);
    if (*cached == i && d > 0 && Y[d] == Y[d - 1]) return FBF_OK;
    *cached = 0;
    if ((st = fbf__system_matrix_row(ctx->sys, i, d, ctx->row)) == FBF_OK) *cached = i;
    return st;
}

/* - (K du)_(i,d) + dP S_d,i of the factored matrix's geometry. */
static fbf_status elastic_at(fbf__step_ctx *ctx, int i, int d, const double *du, double dP,
                             double *r,
                             int *cached)
{
    const int N = ctx->N;
    fbf_status st = stiffness_row(ctx, i, d, cached);
    int j;
    if (st != FBF_OK) return st;
    *r = dP * ctx->sys->snap[4 + d][i];
    if (coupled(ctx)) {
        for (j = 1; j <= 3 * N; j++) *r -= ctx->row[j] * du[j];
        return FBF_OK;
    }
    for (j = 1; j <= N; j++) *r -= ctx->row[j] * du[j + d * N];
    return FBF_OK;
}

/* Linear mode's increment: the loads at the fixed axes only (the elastic part when read). */
static void add_linear(fbf__step_ctx *ctx)
{
    const int N = ctx->N;
    const int *fixed = ctx->p->Fixed;
    double *sum = ctx->now->reaction_loads;
    int i, d;
    for (d = 0; d < 3; d++) /* rows in the system's order: one pass over each axis's */
        for (i = 1; i <= N; i++)
            if (fixed[i + d * N] == 1) sum[3 * (i - 1) + d] += load_at(ctx, i, d);
    ctx->now->reaction_moved = 1;
}

fbf_status fbf__reactions_add(fbf__step_ctx *ctx, const double *du, double dP)
{
    const int N = ctx->N;
    int i, d, cached = 0;
    if (ctx->mode == FBF_MODE_LINEAR) {
        add_linear(ctx);
        return FBF_OK;
    }
    for (i = 1; i <= N; i++)
        for (d = 0; d < 3; d++) {
            double r = 0.0;
            fbf_status st;
            if (ctx->p->Fixed[i + d * N] != 1) continue; /* free, or a pin (it carries nothing) */
            if ((st = elastic_at(ctx, i, d, du, dP, &r, &cached)) != FBF_OK) return st;
            ctx->now->reaction[3 * (i - 1) + d] += r + load_at(ctx, i, d);
        }
    return FBF_OK;
}

/* du[1..3N] = the displacement since the reactions' base (linear mode). */
static void since_base(fbf__step_ctx *ctx, double *du)
{
    const int N = ctx->N;
    int i, d;
    for (d = 0; d < 3; d++) {
        const double *s = d == 0 ? ctx->p->X : d == 1 ? ctx->p->Y : ctx->p->Z;
        for (i = 1; i <= N; i++)
            du[i + d * N] = s[i] - ctx->rest[d][i] - ctx->now->reaction_base[3 * (i - 1) + d];
    }
}

/* Linear mode: out = reaction + loads - K (u - u_base) + (P - P_base) S at the fixed axes. */
fbf_status fbf__reactions_linear(fbf__step_ctx *ctx, double *out)
{
    const int N = ctx->N;
    double *du = ctx->predictor; /* free between steps */
    int i, d, cached = 0;
    memcpy(out, ctx->now->reaction, 3 * (size_t)N * sizeof *out);
    if (!ctx->now->reaction_moved) return FBF_OK;
    since_base(ctx, du);
    for (i = 1; i <= N; i++)
        for (d = 0; d < 3; d++) {
            double r;
            fbf_status st;
            if (ctx->p->Fixed[i + d * N] != 1) continue;
            st = elastic_at(ctx, i, d, du, ctx->now->pressure - ctx->now->reaction_base_pressure,
                            &r, &cached);
            if (st != FBF_OK) return st;
            out[3 * (i - 1) + d] += r + ctx->now->reaction_loads[3 * (i - 1) + d];
        }
    return FBF_OK;
}

fbf_status fbf__reactions_restart(fbf__step_ctx *ctx, int count, const int *vertices,
                                       unsigned axes)
{
    const int N = ctx->N, moved = ctx->mode == FBF_MODE_LINEAR && ctx->now->reaction_moved;
    double *du = ctx->predictor, *value = ctx->rhs; /* free between steps */
    int k, d, cached = 0;
    if (moved) since_base(ctx, du);
    for (k = 0; k < count; k++) /* first the values: a failure changes nothing */
        for (d = 0; d < 3; d++) {
            const int i = vertices[k] + 1, q = 3 * (i - 1) + d, fixing = (axes >> d) & 1u;
            double elastic = 0.0;
            fbf_status st;
            if ((ctx->p->Fixed[i + d * N] == 1) == fixing) continue;
            if (moved && (st = elastic_at(ctx, i, d, du, ctx->now->pressure - ctx->now->reaction_base_pressure,
                                          &elastic, &cached)) != FBF_OK)
                return st;
            /* a new fix has carried nothing yet (its sum is 0 now); a freed one keeps what it
             * carries now */
            value[1 + q] = fixing ? -elastic
                                  : ctx->now->reaction[q] + ctx->now->reaction_loads[q] + elastic;
            if (ctx->mode != FBF_MODE_LINEAR) value[1 + q] = fixing ? 0.0 : ctx->now->reaction[q];
        }
    for (k = 0; k < count; k++)
        for (d = 0; d < 3; d++) {
            const int i = vertices[k] + 1, q = 3 * (i - 1) + d;
            if ((ctx->p->Fixed[i + d * N] == 1) == (int)((axes >> d) & 1u)) continue;
            ctx->now->reaction[q] = value[1 + q];
            ctx->now->reaction_loads[q] = 0.0;
        }
    return FBF_OK;
}

/* Linear mode, before the stiffness changes: what the fixed axes took is kept, and the sums
 * start again from the current shape. */
fbf_status fbf__reactions_fold(fbf__step_ctx *ctx)
{
    const int N = ctx->N;
    fbf_status st;
    int i, d;
    if (ctx->mode != FBF_MODE_LINEAR || !ctx->now->reaction_moved) return FBF_OK;
    if ((st = fbf__reactions_linear(ctx, ctx->now->reaction)) != FBF_OK) return st;
    for (d = 0; d < 3; d++) {
        const double *s = d == 0 ? ctx->p->X : d == 1 ? ctx->p->Y : ctx->p->Z;
        for (i = 1; i <= N; i++) ctx->now->reaction_base[3 * (i - 1) + d] = s[i] - ctx->rest[d][i];
    }
    ctx->now->reaction_base_pressure = ctx->now->pressure;
    memset(ctx->now->reaction_loads, 0, 3 * (size_t)N * sizeof(double));
    ctx->now->reaction_moved = 0;
    return FBF_OK;
}

int fbf__reactions_need_rows(const fbf__step_ctx *ctx)
{
    return ctx->mode == FBF_MODE_LINEAR && ctx->now->reaction_moved;
}

fbf_status fbf__reactions_sum_rows(fbf__step_ctx *ctx, int first, const int *next,
                                   double *const sum[3])
{
    const int N = ctx->N;
    const int width = coupled(ctx) ? 3 * N : N;
    int v, d, j, cached = 0;
    for (d = 0; d < 3; d++) memset(sum[d], 0, ((size_t)width + 1) * sizeof(double));
    for (v = first; v >= 0; v = next[v])
        for (d = 0; d < 3; d++) {
            fbf_status st = stiffness_row(ctx, v + 1, d, &cached);
            if (st != FBF_OK) return st;
            for (j = 1; j <= width; j++) sum[d][j] += ctx->row[j];
        }
    return FBF_OK;
}

void fbf__reactions_sum(const fbf__step_ctx *ctx, int first, const int *next,
                        double *const sum[3], double out[3])
{
    const int N = ctx->N;
    const fbf__state *now = ctx->now;
    int v, d, j;
    out[0] = out[1] = out[2] = 0.0;
    for (v = first; v >= 0; v = next[v])
        for (d = 0; d < 3; d++) out[d] += now->reaction[3 * v + d];
    if (!fbf__reactions_need_rows(ctx)) return;
    for (d = 0; d < 3; d++) { /* as fbf__reactions_linear, summed over the list */
        const double dP = now->pressure - now->reaction_base_pressure;
        double elastic = 0.0;
        int e;
        for (e = coupled(ctx) ? 0 : d; e <= (coupled(ctx) ? 2 : d); e++) {
            const double *s = e == 0 ? ctx->p->X : e == 1 ? ctx->p->Y : ctx->p->Z;
            const double *row = sum[d] + (coupled(ctx) ? e * N : 0);
            for (j = 1; j <= N; j++)
                elastic += row[j] * (s[j] - ctx->rest[e][j] - now->reaction_base[3 * (j - 1) + e]);
        }
        out[d] -= elastic;
        for (v = first; v >= 0; v = next[v])
            out[d] += now->reaction_loads[3 * v + d] + dP * ctx->sys->snap[4 + d][v + 1];
    }
}
