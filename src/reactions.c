/* Reactions: the force each fixed axis exerts on its support (fiberfluid.h,
 * fbf_body_get_reactions). At a fixed axis the increment's equation K du - dP S = dB + dF_c
 * does not hold: the support supplies the difference. Summed over the increments, and with the
 * contact forces, the applied forces and the hydrostatic loads, they balance: the rows of each
 * K_d sum to zero (a graph Laplacian) and so do the S_i of a closed surface. */
#include "body.h"

#include "common.h"

fbf_status fbf__body_add_reactions(fbf_body *b, const double *du, double dP)
{
    const int N = b->N;
    int i, d, j;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= N; i++) {
            double r;
            fbf_status st;
            if (b->p.Fixed[i + d * N] != 1) continue; /* free, or a pin (it carries nothing) */
            if ((st = fbf__system_matrix_row(&b->sys, i, d, b->row)) != FBF_OK) return st;
            r = b->rhs[i + d * N] + dP * b->sys.snap[4 + d][i];
            for (j = 1; j <= N; j++) r -= b->row[j] * du[j + d * N];
            if (b->contact_force)
                r += b->contact.pending[3 * (i - 1) + d] - b->contact_force[3 * (i - 1) + d];
            b->reaction[3 * (i - 1) + d] += r;
        }
    return FBF_OK;
}
