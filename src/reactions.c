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
#include "body.h"

#include "common.h"

#include <string.h>

/* The loads and contact-force change of the increment at the fixed axes. */
static double load_at(const fbf_body *b, int i, int d)
{
    double r = b->rhs[i + d * b->N];
    if (b->now.contact_force)
        r += b->contact.pending[3 * (i - 1) + d] - b->now.contact_force[3 * (i - 1) + d];
    return r;
}

/* Row i of K_d of the factored matrix's geometry into b->row, kept for the next axis of the
 * same vertex when the moduli agree (the rows differ only by Y_d: Eq. 6-7). *cached: the
 * vertex of b->row (0: none). */
static fbf_status stiffness_row(fbf_body *b, int i, int d, int *cached)
{
    const double Y[3] = {b->p.Yx, b->p.Yy, b->p.Yz};
    fbf_status st;
    if (*cached == i && d > 0 && Y[d] == Y[d - 1]) return FBF_OK;
    *cached = 0;
    if ((st = fbf__system_matrix_row(&b->sys, i, d, b->row)) == FBF_OK) *cached = i;
    return st;
}

/* - (K_d du)_i + dP S_d,i of the factored matrix's geometry. */
static fbf_status elastic_at(fbf_body *b, int i, int d, const double *du, double dP, double *r,
                             int *cached)
{
    const int N = b->N;
    fbf_status st = stiffness_row(b, i, d, cached);
    int j;
    if (st != FBF_OK) return st;
    *r = dP * b->sys.snap[4 + d][i];
    for (j = 1; j <= N; j++) *r -= b->row[j] * du[j + d * N];
    return FBF_OK;
}

fbf_status fbf__body_add_reactions(fbf_body *b, const double *du, double dP)
{
    const int N = b->N;
    int i, d, cached = 0;
    for (i = 1; i <= N; i++)
        for (d = 0; d < 3; d++) {
            double r = 0.0;
            fbf_status st;
            if (b->p.Fixed[i + d * N] != 1) continue; /* free, or a pin (it carries nothing) */
            if (b->mode == FBF_MODE_LINEAR) { /* the elastic part when read (see above) */
                b->now.reaction_loads[3 * (i - 1) + d] += load_at(b, i, d);
                continue;
            }
            if ((st = elastic_at(b, i, d, du, dP, &r, &cached)) != FBF_OK) return st;
            b->now.reaction[3 * (i - 1) + d] += r + load_at(b, i, d);
        }
    b->now.reaction_moved |= b->mode == FBF_MODE_LINEAR;
    return FBF_OK;
}

/* du[1..3N] = the displacement since the reactions' base (linear mode). */
static void since_base(fbf_body *b, double *du)
{
    const int N = b->N;
    int i, d;
    for (d = 0; d < 3; d++) {
        const double *s = d == 0 ? b->p.X : d == 1 ? b->p.Y : b->p.Z;
        for (i = 1; i <= N; i++)
            du[i + d * N] = s[i] - b->rest[d][i] - b->now.reaction_base[3 * (i - 1) + d];
    }
}

/* Linear mode: out = reaction + loads - K (u - u_base) + (P - P_base) S at the fixed axes. */
fbf_status fbf__body_linear_reactions(fbf_body *b, double *out)
{
    const int N = b->N;
    double *du = b->predictor; /* free between steps */
    int i, d, cached = 0;
    memcpy(out, b->now.reaction, 3 * (size_t)N * sizeof *out);
    if (!b->now.reaction_moved) return FBF_OK;
    since_base(b, du);
    for (i = 1; i <= N; i++)
        for (d = 0; d < 3; d++) {
            double r;
            fbf_status st;
            if (b->p.Fixed[i + d * N] != 1) continue;
            st = elastic_at(b, i, d, du, b->now.pressure - b->now.reaction_base_pressure, &r, &cached);
            if (st != FBF_OK) return st;
            out[3 * (i - 1) + d] += r + b->now.reaction_loads[3 * (i - 1) + d];
        }
    return FBF_OK;
}

fbf_status fbf__body_restart_reactions(fbf_body *b, int count, const int *vertices,
                                       unsigned axes)
{
    const int N = b->N, moved = b->mode == FBF_MODE_LINEAR && b->now.reaction_moved;
    double *du = b->predictor, *value = b->rhs; /* free between steps */
    int k, d, cached = 0;
    if (moved) since_base(b, du);
    for (k = 0; k < count; k++) /* first the values: a failure changes nothing */
        for (d = 0; d < 3; d++) {
            const int i = vertices[k] + 1, q = 3 * (i - 1) + d, fixing = (axes >> d) & 1u;
            double elastic = 0.0;
            fbf_status st;
            if ((b->p.Fixed[i + d * N] == 1) == fixing) continue;
            if (moved && (st = elastic_at(b, i, d, du, b->now.pressure - b->now.reaction_base_pressure,
                                          &elastic, &cached)) != FBF_OK)
                return st;
            /* a new fix has carried nothing yet (its sum is 0 now); a freed one keeps what it
             * carries now */
            value[1 + q] = fixing ? -elastic : b->now.reaction[q] + b->now.reaction_loads[q] + elastic;
            if (b->mode != FBF_MODE_LINEAR) value[1 + q] = fixing ? 0.0 : b->now.reaction[q];
        }
    for (k = 0; k < count; k++)
        for (d = 0; d < 3; d++) {
            const int i = vertices[k] + 1, q = 3 * (i - 1) + d;
            if ((b->p.Fixed[i + d * N] == 1) == (int)((axes >> d) & 1u)) continue;
            b->now.reaction[q] = value[1 + q];
            b->now.reaction_loads[q] = 0.0;
        }
    return FBF_OK;
}

/* Linear mode, before the stiffness changes: what the fixed axes took is kept, and the sums
 * start again from the current shape. */
fbf_status fbf__body_fold_reactions(fbf_body *b)
{
    const int N = b->N;
    fbf_status st;
    int i, d;
    if (b->mode != FBF_MODE_LINEAR || !b->now.reaction_moved) return FBF_OK;
    if ((st = fbf__body_linear_reactions(b, b->now.reaction)) != FBF_OK) return st;
    for (d = 0; d < 3; d++) {
        const double *s = d == 0 ? b->p.X : d == 1 ? b->p.Y : b->p.Z;
        for (i = 1; i <= N; i++) b->now.reaction_base[3 * (i - 1) + d] = s[i] - b->rest[d][i];
    }
    b->now.reaction_base_pressure = b->now.pressure;
    memset(b->now.reaction_loads, 0, 3 * (size_t)N * sizeof(double));
    b->now.reaction_moved = 0;
    return FBF_OK;
}
