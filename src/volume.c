/* Exact incompressibility. The paper keeps the volume with the linearised row S . u = 0 (Eq. 5):
 * to first order in nonlinear mode, and in linear mode only the rest shape's row, so the fluid
 * gains volume as the shape moves away from rest. After each increment this file projects the
 * shape back onto V(s) = V_target along the pressure response w = K^-1 S: the correction is what
 * a uniform pressure change does to the body, so the pressure it adds is physical. */
#include "volume.h"

#include "common.h"
#include "validate.h"

#include <float.h>
#include <math.h>

double fbf__body_volume(const fbf_body *b)
{
    fbf__surface s;
    int c;
    s.coord[0] = b->p.X; /* the paper's arrays: 1-based, per axis (validate.h) */
    s.coord[1] = b->p.Y;
    s.coord[2] = b->p.Z;
    for (c = 0; c < 3; c++) s.corner[c] = b->p.V[c + 1] + 1;
    s.vertex_stride = 1;
    s.triangle_stride = 1;
    s.triangle_count = b->p.NFaces;
    return fbf__surface_volume(&s, 1); /* from vertex 1 */
}

/* V(s) and dV/dc of V(s + c w) at c = 0 in one pass over the faces: V = sum_k (a - o) . A_k / 3
 * about vertex 1 (as fbf__body_volume), and sum_i g_i . w_i with g_i = 1/3 sum_{k at i} A_k
 * (the gradient of the divergence-theorem volume of a closed surface), summed face by face:
 * sum_k A_k . (w_a + w_b + w_c) / 3. *area gets sum_k |A_k|_1 of the same shape (at most
 * sqrt 3 times the area: it only scales the rounding floor below). */
static double volume_slope(const fbf_paper *p, double *const *w, double *volume, double *area)
{
    const double *s[3] = {p->X, p->Y, p->Z};
    double slope = 0.0, total = 0.0, v = 0.0;
    int k, d;
    for (k = 1; k <= p->NFaces; k++) {
        const int a = p->V[1][k], bb = p->V[2][k], c = p->V[3][k];
        double e1[3], e2[3], wsum[3], A[3], r[3];
        for (d = 0; d < 3; d++) {
            e1[d] = s[d][bb] - s[d][a];
            e2[d] = s[d][c] - s[d][a];
            r[d] = s[d][a] - s[d][1];
            wsum[d] = w[d][a] + w[d][bb] + w[d][c];
        }
        A[0] = e1[1] * e2[2] - e1[2] * e2[1]; /* 2 A_k = e1 x e2 */
        A[1] = e1[2] * e2[0] - e1[0] * e2[2];
        A[2] = e1[0] * e2[1] - e1[1] * e2[0];
        slope += A[0] * wsum[0] + A[1] * wsum[1] + A[2] * wsum[2];
        v += r[0] * A[0] + r[1] * A[1] + r[2] * A[2];
        total += fabs(A[0]) + fabs(A[1]) + fabs(A[2]); /* >= |2 A_k|, no root */
    }
    *volume = v / 6.0;
    *area = 0.5 * total;
    return slope / 6.0;
}

static void move_along(fbf_body *b, double *const *w, double c)
{
    double *s[3] = {b->p.X, b->p.Y, b->p.Z};
    int i, d;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= b->N; i++) s[d][i] += c * w[d][i];
    b->pressure += c; /* w is the response to a unit pressure increment */
}

/* The volume that the rounding of the coordinates alone can change: a few units in the last
 * place of the largest coordinate times the surface area (of the shape now: a large shrink
 * changes it). Far from the origin (world coordinates of 10^6 for a body of size 1) it is above
 * 1e-12 V, and no shape with those coordinates is closer. */
static double rounding_volume(const fbf_body *b, double area)
{
    const double *s[3] = {b->p.X, b->p.Y, b->p.Z};
    double largest = 0.0;
    int i, d;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= b->N; i++) {
            const double x = fabs(s[d][i]);
            largest = x > largest ? x : largest;
        }
    return 4.0 * DBL_EPSILON * largest * area;
}

fbf_status fbf__keep_volume(fbf_body *b, double goal, int hold_contacts, int *iterations)
{
    double **w = fbf__constraints_direction(b); /* sys.Z, or with new fixes held */
    double error = 0.0;
    int it;
    hold_contacts = hold_contacts && b->contact_force;
    if (hold_contacts) { /* the tools hold their vertices while the pressure moves */
        fbf_status st = fbf__contact_volume_direction(b, &w);
        if (st != FBF_OK) return st;
    }
    for (it = 0; it <= FBF__VOLUME_MAX_ITERATIONS; it++) {
        double V, area;
        const double slope = volume_slope(&b->p, w, &V, &area);
        error = (V - goal) / goal;
        if (fabs(V - goal) <= fmax(FBF__VOLUME_TOLERANCE * goal, rounding_volume(b, area)))
            return FBF_OK;
        if (it == FBF__VOLUME_MAX_ITERATIONS || !fbf__is_finite(V)) break;
        if (!(slope > 0.0))
            return fbf__body_fail(b, FBF_E_DIVERGED, "the volume is lost: at V/V_target = %.6g "
                                  "a pressure increase no longer increases it (the shape "
                                  "folded); take more increments or set a tolerance",
                                  V / goal);
        move_along(b, w, -(V - goal) / slope);
        if (hold_contacts) fbf__contact_volume_step(b, -(V - goal) / slope);
        ++*iterations;
    }
    return fbf__body_fail(b, FBF_E_DIVERGED, "the volume Newton did not converge in %d "
                          "iterations ((V - V_target)/V_target = %.3g); take more increments "
                          "or set a tolerance", FBF__VOLUME_MAX_ITERATIONS, error);
}
