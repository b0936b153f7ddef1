/* Exact incompressibility. The paper keeps the volume with the linearised row S . u = 0 (Eq. 5):
 * to first order in nonlinear mode, and in linear mode only the rest shape's row, so the fluid
 * gains volume as the shape moves away from rest. After each increment this file projects the
 * shape back onto V(s) = V_target along the pressure response w = K^-1 S: the correction is what
 * a uniform pressure change does to the body, so the pressure it adds is physical. */
#include "volume.h"

#include "common.h"
#include "validate.h"
#include "vec3.h"

#include <string.h>

#include <float.h>
#include <math.h>

double fbf__paper_volume(const fbf_paper *p)
{
    fbf__surface s;
    int c;
    s.coord[0] = p->X; /* the paper's arrays: 1-based, per axis (validate.h) */
    s.coord[1] = p->Y;
    s.coord[2] = p->Z;
    for (c = 0; c < 3; c++) s.corner[c] = p->V[c + 1] + 1;
    s.vertex_stride = 1;
    s.triangle_stride = 1;
    s.triangle_count = p->NFaces;
    return fbf__surface_volume(&s, 1); /* from vertex 1 */
}

/* V(s + c w) = cf[0] + c cf[1] + c^2 cf[2] + c^3 cf[3]: the divergence-theorem volume of a
 * closed surface, sum_k (a . (b x c)) / 6 over the faces with the corners about vertex 1, is
 * cubic in c, so one pass over the faces gives the whole Newton line (cf[1] = sum_i g_i . w_i,
 * g_i = 1/3 sum_{k at i} A_k, the slope). *area gets sum_k |A_k|_1 (at most sqrt 3 times the
 * area: it only scales the rounding floor below). */
static void volume_cubic(const fbf_paper *p, double *const *w, double cf[4], double mag[4],
                         double *area)
{
    const double *s[3] = {p->X, p->Y, p->Z};
    double total = 0.0;
    int k, d, q;
    for (q = 0; q < 4; q++) cf[q] = mag[q] = 0.0;
    for (k = 1; k <= p->NFaces; k++) {
        const int v[3] = {p->V[1][k], p->V[2][k], p->V[3][k]};
        double x[3][3], u[3][3], bc[3], bu[3], ub[3], uu[3], e1[3], e2[3], A[3];
        for (q = 0; q < 3; q++)
            for (d = 0; d < 3; d++) {
                x[q][d] = s[d][v[q]] - s[d][1];
                u[q][d] = w[d][v[q]];
            }
        fbf__vec3_cross(x[1], x[2], bc); /* (b + c u_b) x (c + c u_c) = bc + c (bu + ub) + c^2 uu */
        fbf__vec3_cross(x[1], u[2], bu);
        fbf__vec3_cross(u[1], x[2], ub);
        fbf__vec3_cross(u[1], u[2], uu);
        for (d = 0; d < 3; d++) bu[d] += ub[d];
        {
            const double t[4] = {fbf__vec3_dot(x[0], bc),
                                 fbf__vec3_dot(x[0], bu) + fbf__vec3_dot(u[0], bc),
                                 fbf__vec3_dot(x[0], uu) + fbf__vec3_dot(u[0], bu),
                                 fbf__vec3_dot(u[0], uu)};
            for (q = 0; q < 4; q++) {
                cf[q] += t[q];
                mag[q] += fabs(t[q]);
            }
        }
        for (d = 0; d < 3; d++) {
            e1[d] = x[1][d] - x[0][d];
            e2[d] = x[2][d] - x[0][d];
        }
        fbf__vec3_cross(e1, e2, A); /* 2 A_k */
        total += fabs(A[0]) + fabs(A[1]) + fabs(A[2]);
    }
    for (q = 0; q < 4; q++) {
        cf[q] /= 6.0;
        mag[q] /= 6.0;
    }
    *area = 0.5 * total;
}

/* The pressure response w = sys.Z as a shape of its own: g_i(w) = dV/dx_i at x = w (1/6 of the
 * sum of (w_b - w_a) x (w_c - w_a) over the faces at i) and V(w) = sum_i w_i . g_i(w) / 3,
 * kept for the factor's generation. The volume being a cubic form, V(x + c w) = V(x) +
 * c g(x) . w + c^2 x . g(w) + c^3 V(w): with them, a Newton line along Z costs one light pass
 * over the faces (their area vectors) and O(N) sums (linear mode: Z is the factor's for good). */
static fbf_status response_shape(fbf__step_ctx *ctx)
{
    const fbf_paper *p = ctx->p;
    double *const *w = ctx->sys->Z;
    int k, d, q, i;
    if (ctx->vol->wgrad[0] && ctx->vol->generation == ctx->sys->generation) return FBF_OK;
    for (d = 0; d < 3; d++) {
        if (!ctx->vol->wgrad[d] &&
            !(ctx->vol->wgrad[d] = fbf__calloc(ctx->allocator, (size_t)ctx->N + 1,
                                                        sizeof(double))))
            return FBF_E_NOMEM;
        memset(ctx->vol->wgrad[d], 0, ((size_t)ctx->N + 1) * sizeof(double));
    }
    for (k = 1; k <= p->NFaces; k++) {
        const int v[3] = {p->V[1][k], p->V[2][k], p->V[3][k]};
        double e1[3], e2[3], A[3];
        for (d = 0; d < 3; d++) {
            e1[d] = w[d][v[1]] - w[d][v[0]];
            e2[d] = w[d][v[2]] - w[d][v[0]];
        }
        fbf__vec3_cross(e1, e2, A);
        for (q = 0; q < 3; q++)
            for (d = 0; d < 3; d++) ctx->vol->wgrad[d][v[q]] += A[d] / 6.0;
    }
    ctx->vol->volume = 0.0;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= ctx->N; i++) ctx->vol->volume += w[d][i] * ctx->vol->wgrad[d][i] / 3.0;
    ctx->vol->generation = ctx->sys->generation;
    return FBF_OK;
}

/* volume_cubic along sys.Z from its response shape: the faces give V(x) and g(x) . w (the
 * corners about vertex 1, as volume_cubic), the vertices x . g(w). */
static void volume_cubic_z(const fbf__step_ctx *ctx, double cf[4], double mag[4], double *area)
{
    const fbf_paper *p = ctx->p;
    double *const *w = ctx->sys->Z;
    const double *s[3] = {p->X, p->Y, p->Z};
    double total = 0.0;
    int k, d, i;
    for (d = 0; d < 4; d++) cf[d] = mag[d] = 0.0;
    for (k = 1; k <= p->NFaces; k++) {
        const int a = p->V[1][k], bb = p->V[2][k], c = p->V[3][k];
        double e1[3], e2[3], A[3], r[3], ws[3], t0, t1;
        for (d = 0; d < 3; d++) {
            e1[d] = s[d][bb] - s[d][a];
            e2[d] = s[d][c] - s[d][a];
            r[d] = s[d][a] - s[d][1];
            ws[d] = w[d][a] + w[d][bb] + w[d][c];
        }
        fbf__vec3_cross(e1, e2, A); /* 2 A_k */
        t0 = fbf__vec3_dot(r, A);
        t1 = fbf__vec3_dot(ws, A);
        cf[0] += t0, mag[0] += fabs(t0);
        cf[1] += t1, mag[1] += fabs(t1);
        total += fabs(A[0]) + fabs(A[1]) + fabs(A[2]);
    }
    for (d = 0; d < 2; d++) cf[d] /= 6.0, mag[d] /= 6.0;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= ctx->N; i++) {
            const double t = (s[d][i] - s[d][1]) * ctx->vol->wgrad[d][i];
            cf[2] += t, mag[2] += fabs(t);
        }
    cf[3] = ctx->vol->volume;
    mag[3] = fabs(ctx->vol->volume);
    *area = 0.5 * total;
}

/* Whether the cubic's coefficients hold all of V along w: its terms are products of three
 * coordinates or components of w, so a w far from 1 (a stiffness of 10^300 gives |w| ~ 1e-300)
 * underflows or overflows them, and the Newton must measure the shape instead of trusting the
 * cubic. */
static int cubic_in_range(const fbf__step_ctx *ctx, double *const *w)
{
    double largest = 0.0;
    int i, d;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= ctx->N; i++) {
            const double x = fabs(w[d][i]);
            largest = x > largest ? x : largest;
        }
    return largest > 1e-90 && largest < 1e90;
}

/* A bound on the rounding of the cubic's value at c: its sums' terms were mag (a shrink far
 * below the shape's volume leaves the value to cancellation, and the pass must look). */
static double cubic_rounding(const double mag[4], double c)
{
    const double a = fabs(c);
    return 16.0 * DBL_EPSILON * (mag[0] + a * (mag[1] + a * (mag[2] + a * mag[3])));
}

/* The c nearest 0 with V(s + c w) = goal on the cubic, by Newton from 0 (the slope cf[1] > 0);
 * *reached the cubic's value there. */
static double cubic_step(const double cf[4], double goal, double *reached)
{
    double c = 0.0, f = cf[0] - goal;
    int it;
    for (it = 0; it < 50 && f != 0.0; it++) {
        const double slope = cf[1] + c * (2.0 * cf[2] + 3.0 * c * cf[3]);
        double next;
        if (!(slope > 0.0)) break;
        next = c - f / slope;
        if (next == c) break;
        c = next;
        f = cf[0] + c * (cf[1] + c * (cf[2] + c * cf[3])) - goal;
    }
    *reached = f + goal;
    return c;
}

static void move_along(fbf__step_ctx *ctx, double *const *w, double c)
{
    double *s[3] = {ctx->p->X, ctx->p->Y, ctx->p->Z};
    int i, d;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= ctx->N; i++) s[d][i] += c * w[d][i];
    ctx->now->pressure += c; /* w is the response to a unit pressure increment */
}

/* The volume that the rounding of the coordinates alone can change: a few units in the last
 * place of the largest coordinate times the surface area (of the shape now: a large shrink
 * changes it). Far from the origin (world coordinates of 10^6 for a body of size 1) it is above
 * 1e-12 V, and no shape with those coordinates is closer. */
static double rounding_volume(const fbf__step_ctx *ctx, double area)
{
    const double *s[3] = {ctx->p->X, ctx->p->Y, ctx->p->Z};
    double largest = 0.0;
    int i, d;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= ctx->N; i++) {
            const double x = fabs(s[d][i]);
            largest = x > largest ? x : largest;
        }
    return 4.0 * DBL_EPSILON * largest * area;
}

fbf_status fbf__keep_volume(fbf__step_ctx *ctx, double goal, int hold_contacts, int *iterations)
{
    double **w = fbf__constraints_direction(ctx); /* sys.Z, or with new fixes held */
    double error = 0.0;
    int it;
    int along_z, trust_cubic;
    hold_contacts = hold_contacts && ctx->now->contact_force;
    if (hold_contacts) { /* the tools hold their vertices while the pressure moves */
        fbf_status st = fbf__contact_volume_direction(ctx, &w);
        if (st != FBF_OK) return st;
    }
    along_z = w == ctx->sys->Z;
    trust_cubic = cubic_in_range(ctx, w);
    if (along_z) {
        fbf_status st = response_shape(ctx);
        if (st != FBF_OK) return st;
    }
    for (it = 0; it <= FBF__VOLUME_MAX_ITERATIONS; it++) {
        double cf[4], mag[4], area, reached, c;
        if (along_z) volume_cubic_z(ctx, cf, mag, &area);
        else volume_cubic(ctx->p, w, cf, mag, &area);
        error = (cf[0] - goal) / goal;
        ctx->vol->known = cf[0]; /* of the shape now */
        if (fabs(cf[0] - goal) <= fmax(FBF__VOLUME_TOLERANCE * goal, rounding_volume(ctx, area)))
            return FBF_OK;
        if (it == FBF__VOLUME_MAX_ITERATIONS || !fbf__is_finite(cf[0])) break;
        if (!(cf[1] > 0.0))
            return fbf__step_fail(ctx, FBF_E_DIVERGED, "the volume is lost: at V/V_target = %.6g "
                                  "a pressure increase no longer increases it (the shape "
                                  "folded); take more increments or set a tolerance",
                                  cf[0] / goal);
        c = cubic_step(cf, goal, &reached);
        move_along(ctx, w, c);
        if (hold_contacts) fbf__contact_volume_step(ctx, c);
        ++*iterations;
        /* the cubic is V along w up to the rounding of its sums: when it reaches the goal by
         * more than that, so does the shape, and no pass is needed to see it */
        ctx->vol->known = NAN; /* the cubic's value is not V to the last bits */
        if (trust_cubic &&
            fabs(reached - goal) + cubic_rounding(mag, c) <= 0.25 * FBF__VOLUME_TOLERANCE * goal)
            return FBF_OK;
    }
    return fbf__step_fail(ctx, FBF_E_DIVERGED, "the volume Newton did not converge in %d "
                          "iterations ((V - V_target)/V_target = %.3g); take more increments "
                          "or set a tolerance", FBF__VOLUME_MAX_ITERATIONS, error);
}
