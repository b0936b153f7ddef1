/* Exact incompressibility (docs/method.md, "Exact volume"): Newton on the true enclosed volume
 * after an increment. */
#ifndef FBF_VOLUME_H
#define FBF_VOLUME_H

#include "step_ctx.h"

/* The volume is kept to |V - V_target| <= FBF__VOLUME_TOLERANCE V_target, or to what the
 * rounding of the coordinates allows when that is more (a body far from the origin). */
#define FBF__VOLUME_TOLERANCE 1e-12
/* Newton iterations before the volume is declared lost (2 or 3 are the rule, quadratic). */
#define FBF__VOLUME_MAX_ITERATIONS 30

/* The enclosed volume of the shape now in p (fbf_body_volume's). */
double fbf__paper_volume(const fbf_paper *p);

/* Newton on V(s + c w) = goal along w = K^-1 S, the displacement a unit pressure increment
 * causes (sys->Z, of the factor in use): each iteration c = -(V - goal) / (g . w) with
 * g_i = 1/3 sum_{k at i} A_k the exact dV/ds_i, then s += c w and P += c. Adds its iterations to
 * *iterations. FBF_E_DIVERGED, with a message, when a pressure increase no longer increases the
 * volume or FBF__VOLUME_MAX_ITERATIONS do not reach the tolerance. p's geometry is stale after
 * it (the caller recomputes it). hold_contacts: w holds the tools' pushed vertices
 * (src/contact.c); 0 uses Z alone (the midpoint's half-way shape, which only gives S, h). */
fbf_status fbf__keep_volume(fbf__step_ctx *ctx, double goal, int hold_contacts, int *iterations);

#endif
