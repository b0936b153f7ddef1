/* The supports' reactions (src/reactions.c): what each fixed axis carries, kept in the state. */
#ifndef FBF_REACTIONS_H
#define FBF_REACTIONS_H

#include "step_ctx.h"

/* The increment's reactions (src/reactions.c): adds to the state's reaction, at every fixed
 * axis, the loads minus the elastic and pressure forces of the increment's displacement: B + dF_c -
 * (K du - dP S), K and S of the factored matrix (what the support takes). du: p->B layout. */
fbf_status fbf__reactions_add(fbf__step_ctx *ctx, const double *du, double dP);
/* Linear mode: the reactions now into out (3N); and, before the fixed set changes, folds them. */
fbf_status fbf__reactions_linear(fbf__step_ctx *ctx, double *out);
fbf_status fbf__reactions_fold(fbf__step_ctx *ctx);
/* Before fbf_body_fix(vertices[k], axes) for k < count changes which axes are fixed: each
 * changing axis's reaction restarts (a new fix from 0 now, a freed axis keeping what it carries
 * now), one stiffness row per changing axis; the other fixed axes go on as they were. A failure
 * changes nothing. */
fbf_status fbf__reactions_restart(fbf__step_ctx *ctx, int count, const int *vertices,
                                       unsigned axes);
/* The reactions summed over a list of vertices (0-based: first, next[first], ... until -1;
 * every axis of each fixed), into out[3] (a grab's, src/body_grab.c). Nonlinear mode sums the
 * state's, O(list); linear mode also takes - K (u - u_base) + (P - P_base) S at them, its K
 * part through sum[d][1..N], the sum of the list's rows of each K_d of the factored matrix
 * (fbf__reactions_sum_rows): O(list + N). */
void fbf__reactions_sum(const fbf__step_ctx *ctx, int first, const int *next,
                        double *const sum[3], double out[3]);
/* Linear mode: sum[d][1..N] = the sum over the list of row i of K_d of the factored matrix
 * (the elastic model: of its coupled rows, sum[d][1..3N]; the arrays hold 3N + 1). */
fbf_status fbf__reactions_sum_rows(fbf__step_ctx *ctx, int first, const int *next,
                                   double *const sum[3]);
/* Whether fbf__reactions_sum reads the rows' sum (linear mode, a step since the last fold). */
int fbf__reactions_need_rows(const fbf__step_ctx *ctx);

#endif
