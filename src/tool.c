/* Rigid tools: validation, poses and the signed distance of a point (tool.h). */
#include "tool.h"

#include "common.h"
#include "vec3.h"

#include <ccd/ccd.h>
#include <float.h>
#include <math.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * Poses.
 */

int fbf__quat_ok(const double q[4])
{
    const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    return fbf__is_finite(n2) && fabs(sqrt(n2) - 1.0) <= 1e-6;
}

void fbf__quat_matrix(const double q[4], double R[9])
{
    const double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double x = q[0] / n, y = q[1] / n, z = q[2] / n, w = q[3] / n;
    R[0] = 1 - 2 * (y * y + z * z), R[1] = 2 * (x * y - z * w), R[2] = 2 * (x * z + y * w);
    R[3] = 2 * (x * y + z * w), R[4] = 1 - 2 * (x * x + z * z), R[5] = 2 * (y * z - x * w);
    R[6] = 2 * (x * z - y * w), R[7] = 2 * (y * z + x * w), R[8] = 1 - 2 * (x * x + y * y);
}

static void slerp(const double a[4], const double b[4], double f, double out[4])
{
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3], s = 1.0, wa, wb;
    int k;
    if (d < 0.0) d = -d, s = -1.0; /* the short way round */
    if (d > 0.9995) {              /* nearly equal: linear, then normalised by fbf__quat_matrix */
        wa = 1.0 - f, wb = f;
    } else {
        const double th = acos(d);
        wa = sin((1.0 - f) * th) / sin(th), wb = sin(f * th) / sin(th);
    }
    for (k = 0; k < 4; k++) out[k] = wa * a[k] + s * wb * b[k];
}

void fbf__tool_pose_at(fbf__tool *t, const double applied_pos[3], const double applied_rot[4],
                       double f)
{
    int d;
    if (f == 1.0) {
        memcpy(t->pos, t->target_pos, sizeof t->pos);
        memcpy(t->rot, t->target_rot, sizeof t->rot);
    } else {
        for (d = 0; d < 3; d++) t->pos[d] = applied_pos[d] + f * (t->target_pos[d] -
                                                                  applied_pos[d]);
        slerp(applied_rot, t->target_rot, f, t->rot);
    }
    fbf__quat_matrix(t->rot, t->R);
}

void fbf__tool_to_frame(const fbf__tool *t, const double x[3], double q[3])
{
    const double r[3] = {x[0] - t->pos[0], x[1] - t->pos[1], x[2] - t->pos[2]};
    int i;
    for (i = 0; i < 3; i++) q[i] = t->R[i] * r[0] + t->R[3 + i] * r[1] + t->R[6 + i] * r[2];
}

/* A tool-frame vector in body axes: R v. */

static void to_body(const fbf__tool *t, const double v[3], double out[3])
{
    int i;
    for (i = 0; i < 3; i++) out[i] = fbf__vec3_dot(t->R + 3 * i, v); /* row i of R */
}

void fbf__tool_from_frame(const fbf__tool *t, const double q[3], double x[3])
{
    int i;
    to_body(t, q, x);
    for (i = 0; i < 3; i++) x[i] += t->pos[i];
}

/* ---------------------------------------------------------------------------------------------
 * Closed forms, in the tool frame: phi and the outward normal nl at the nearest surface point.
 */

static double box_distance(const double h[3], const double q[3], double nl[3])
{
    double out[3], outside = 0.0, inside = -HUGE_VAL;
    int d, axis = 0;
    for (d = 0; d < 3; d++) {
        const double e = fabs(q[d]) - h[d];
        out[d] = e > 0.0 ? e : 0.0;
        outside += out[d] * out[d];
        if (e > inside) inside = e, axis = d;
    }
    if (outside > 0.0) { /* nearest point on the surface, from outside */
        const double r = sqrt(outside);
        for (d = 0; d < 3; d++) nl[d] = (q[d] < 0.0 ? -out[d] : out[d]) / r;
        return r;
    }
    for (d = 0; d < 3; d++) nl[d] = 0.0;
    nl[axis] = q[axis] < 0.0 ? -1.0 : 1.0; /* the nearest face from inside */
    return inside;
}

/* Within radius of the point c: phi = |q - c| - radius. */
static double ball_distance(const double q[3], const double c[3], double radius, double nl[3])
{
    const double v[3] = {q[0] - c[0], q[1] - c[1], q[2] - c[2]};
    const double r = fbf__vec3_norm(v);
    int d;
    if (r > 0.0)
        for (d = 0; d < 3; d++) nl[d] = v[d] / r;
    else
        nl[0] = 0.0, nl[1] = 0.0, nl[2] = 1.0; /* the centre: any direction is nearest */
    return r - radius;
}

static double cylinder_distance(double radius, double half, const double q[3], double nl[3])
{
    const double rho = sqrt(q[0] * q[0] + q[1] * q[1]);
    const double dr = rho - radius, dz = fabs(q[2]) - half, sz = q[2] < 0.0 ? -1.0 : 1.0;
    const double ex = rho > 0.0 ? q[0] / rho : 1.0, ey = rho > 0.0 ? q[1] / rho : 0.0;
    if (dr > 0.0 && dz > 0.0) { /* beyond the rim */
        const double r = sqrt(dr * dr + dz * dz);
        nl[0] = ex * dr / r, nl[1] = ey * dr / r, nl[2] = sz * dz / r;
        return r;
    }
    if (dr > dz) { /* the side is nearest (inside or out) */
        nl[0] = ex, nl[1] = ey, nl[2] = 0.0;
        return dr;
    }
    nl[0] = 0.0, nl[1] = 0.0, nl[2] = sz; /* a cap */
    return dz;
}

static double closed_form(const fbf__tool *t, const double q[3], double nl[3])
{
    const fbf_tool_def *d = &t->def;
    double c[3] = {0.0, 0.0, 0.0};
    switch (d->shape) {
    case FBF_TOOL_PLANE: nl[0] = 0.0, nl[1] = 0.0, nl[2] = 1.0; return q[2];
    case FBF_TOOL_BOX: return box_distance(d->half_extents, q, nl);
    case FBF_TOOL_SPHERE: return ball_distance(q, c, d->radius, nl);
    case FBF_TOOL_CAPSULE:
        c[2] = q[2] > d->half_length ? d->half_length : q[2] < -d->half_length ? -d->half_length
                                                                                : q[2];
        return ball_distance(q, c, d->radius, nl);
    default: return cylinder_distance(d->radius, d->half_length, q, nl);
    }
}

/* ---------------------------------------------------------------------------------------------
 * Hulls and support functions. Outside: GJK's distance from the point to the shape (exact for a
 * hull; libccd has no distance query). Inside: libccd's GJK + EPA of the point, checked, with
 * MPR as the fallback (docs/contact.md, "Distance queries").
 */

typedef struct ccd_tool {
    const fbf__tool *t;
    int bad; /* the support function returned a value that is not finite */
    /* libccd's EPA loop has no iteration bound (danfis/libccd#7; docs/contact.md, "Distance
     * queries"): a query gets SUPPORT_BUDGET calls of the support, after which tool_support
     * answers the query point itself, which ends EPA's loop (no farther point). */
    const double *query; /* the point penetration() asks about */
    int supports_left;   /* of its support calls */
    int spent;           /* it used them all: its answer is not taken */
} ccd_tool;

enum { SUPPORT_BUDGET = 2000 };

/* The shape's farthest point along the body-frame direction d, in body coordinates. */
static void support_point(ccd_tool *ct, const double d[3], double out[3])
{
    const fbf__tool *t = ct->t;
    double dl[3], p[3] = {0.0, 0.0, 0.0}, pb[3];
    int i, k;
    for (i = 0; i < 3; i++) dl[i] = t->R[i] * d[0] + t->R[3 + i] * d[1] + t->R[6 + i] * d[2];
    if (t->def.shape == FBF_TOOL_SUPPORT) {
        t->def.support(dl, p, t->def.support_user);
    } else { /* HULL: the farthest point */
        double best = -HUGE_VAL;
        for (k = 0; k < t->def.point_count; k++) {
            const double *q = t->points + 3 * k, s = fbf__vec3_dot(q, dl);
            if (s > best) best = s, memcpy(p, q, sizeof p);
        }
    }
    if (!fbf__is_finite(p[0]) || !fbf__is_finite(p[1]) || !fbf__is_finite(p[2])) {
        ct->bad = 1;
        p[0] = p[1] = p[2] = 0.0;
    }
    to_body(t, p, pb);
    for (i = 0; i < 3; i++) out[i] = pb[i] + t->pos[i];
}

/* The point of segment a b nearest the origin; *keep: 1 a, 2 b, 3 both. */
static void nearest_on_segment(const double a[3], const double b[3], double v[3], int *keep)
{
    double ab[3], t;
    int d;
    for (d = 0; d < 3; d++) ab[d] = b[d] - a[d];
    t = -fbf__vec3_dot(a, ab) / fbf__vec3_dot(ab, ab);
    if (!(t > 0.0)) t = 0.0, *keep = 1;
    else if (t >= 1.0) t = 1.0, *keep = 2;
    else *keep = 3;
    for (d = 0; d < 3; d++) v[d] = a[d] + t * ab[d];
}

/* The point of triangle a b c nearest the origin (Ericson, Real-Time Collision Detection 5.1.5,
 * with p = 0); *keep: a bit per vertex used. */
static void nearest_on_triangle(const double a[3], const double b[3], const double c[3],
                                double v[3], int *keep)
{
    double ab[3], ac[3], bc[3], d1, d2, d3, d4, d5, d6, va, vb, vc, den, sv, tw;
    int k;
    for (k = 0; k < 3; k++) ab[k] = b[k] - a[k], ac[k] = c[k] - a[k], bc[k] = c[k] - b[k];
    d1 = -fbf__vec3_dot(ab, a), d2 = -fbf__vec3_dot(ac, a);
    if (d1 <= 0.0 && d2 <= 0.0) { memcpy(v, a, 3 * sizeof *v); *keep = 1; return; }
    d3 = -fbf__vec3_dot(ab, b), d4 = -fbf__vec3_dot(ac, b);
    if (d3 >= 0.0 && d4 <= d3) { memcpy(v, b, 3 * sizeof *v); *keep = 2; return; }
    vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        sv = d1 / (d1 - d3);
        for (k = 0; k < 3; k++) v[k] = a[k] + sv * ab[k];
        *keep = 3;
        return;
    }
    d5 = -fbf__vec3_dot(ab, c), d6 = -fbf__vec3_dot(ac, c);
    if (d6 >= 0.0 && d5 <= d6) { memcpy(v, c, 3 * sizeof *v); *keep = 4; return; }
    vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        tw = d2 / (d2 - d6);
        for (k = 0; k < 3; k++) v[k] = a[k] + tw * ac[k];
        *keep = 5;
        return;
    }
    va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
        tw = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (k = 0; k < 3; k++) v[k] = b[k] + tw * bc[k];
        *keep = 6;
        return;
    }
    den = 1.0 / (va + vb + vc);
    sv = vb * den, tw = vc * den;
    for (k = 0; k < 3; k++) v[k] = a[k] + sv * ab[k] + tw * ac[k];
    *keep = 7;
}

/* The simplex's point nearest the origin into v; the simplex shrinks to the vertices it needs.
 * Returns 0 when the origin is inside the tetrahedron (the point is inside the shape). */
static int reduce(double W[4][3], int *n, double v[3])
{
    double keepv[4][3], best = HUGE_VAL, cand[3], scale = 0.0;
    int keep = 0, k, f, m = 0, flat;
    for (k = 0; k < *n; k++) scale = fmax(scale, fbf__vec3_norm(W[k]));
    if (*n == 1) { memcpy(v, W[0], sizeof W[0]); return 1; }
    if (*n == 2) nearest_on_segment(W[0], W[1], v, &keep);
    if (*n == 3) nearest_on_triangle(W[0], W[1], W[2], v, &keep);
    if (*n == 4) { /* the nearest of the faces the origin lies outside of */
        static const int face[4][4] = {{0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 3, 1}, {1, 2, 3, 0}};
        for (f = 0; f < 4; f++) {
            const int *q = face[f];
            double nrm[3], sd, so;
            int kk;
            fbf__triangle_normal(W[q[0]], W[q[1]], W[q[2]], nrm);
            /* the origin's side of the face (so), and the fourth vertex's (sd) */
            so = -fbf__vec3_dot(nrm, W[q[0]]);
            sd = fbf__vec3_dot(nrm, W[q[3]]) - fbf__vec3_dot(nrm, W[q[0]]);
            flat = fabs(sd) <= 1e-12 * fbf__vec3_norm(nrm) * scale;
            if (!flat && so * sd >= 0.0) continue; /* on the inner side of this face */
            nearest_on_triangle(W[q[0]], W[q[1]], W[q[2]], cand, &kk);
            if (fbf__vec3_dot(cand, cand) < best) {
                best = fbf__vec3_dot(cand, cand);
                memcpy(v, cand, sizeof cand);
                keep = (kk & 1 ? 1 << q[0] : 0) | (kk & 2 ? 1 << q[1] : 0) |
                       (kk & 4 ? 1 << q[2] : 0);
            }
        }
        if (best == HUGE_VAL) return 0;
    }
    for (k = 0; k < *n; k++)
        if (keep & (1 << k)) memcpy(keepv[m++], W[k], sizeof W[k]);
    memcpy(W, keepv, (size_t)m * sizeof W[0]);
    *n = m;
    return 1;
}

/* GJK: the distance from x to the shape; 0 with *inside = 1 when x is in it. */
static double gjk_distance(ccd_tool *ct, const double x[3], double n[3], int *inside)
{
    double W[4][3], v[3], w[3], d[3];
    const double tol = 1e-12 * ct->t->size;
    int count = 1, it, k;
    *inside = 0;
    d[0] = 1.0, d[1] = 0.0, d[2] = 0.0;
    support_point(ct, d, w);
    for (k = 0; k < 3; k++) W[0][k] = v[k] = w[k] - x[k];
    for (it = 0; it < 64; it++) {
        double vv = fbf__vec3_dot(v, v);
        if (vv <= tol * tol) break; /* on the surface (or inside) */
        for (k = 0; k < 3; k++) d[k] = -v[k];
        support_point(ct, d, w);
        for (k = 0; k < 3; k++) w[k] -= x[k];
        /* no point closer along -v: converged */
        if (vv - fbf__vec3_dot(v, w) <= 1e-12 * vv) break;
        memcpy(W[count++], w, sizeof w);
        if (!reduce(W, &count, v)) { *inside = 1; return 0.0; }
        /* no progress (rounding): v is as near as it gets */
        if (fbf__vec3_dot(v, v) >= vv) break;
    }
    if (fbf__vec3_dot(v, v) <= tol * tol) { *inside = 1; return 0.0; }
    {
        const double r = fbf__vec3_norm(v);
        for (k = 0; k < 3; k++) n[k] = -v[k] / r;
        return r;
    }
}

/* The shape's centre in body coordinates (the hull's mean point, the support's def.center). */
static void centre(const ccd_tool *ct, double c[3])
{
    const fbf__tool *t = ct->t;
    double cl[3] = {0.0, 0.0, 0.0};
    int k, d;
    if (t->def.shape == FBF_TOOL_SUPPORT) {
        memcpy(cl, t->def.center, sizeof cl);
    } else {
        for (k = 0; k < t->def.point_count; k++)
            for (d = 0; d < 3; d++) cl[d] += t->points[3 * k + d] / t->def.point_count;
    }
    to_body(t, cl, c);
    for (d = 0; d < 3; d++) c[d] += t->pos[d];
}

/* libccd's queries run in the query point's frame, (y - x) / size: its tolerances and its
 * CCD_EPS are absolute, so a shape of 1e-4 would be resolved 1e4 times more coarsely than one of
 * 1, too coarsely for its contact to converge (docs/contact.md, "Distance queries"). The point
 * is the origin. */
static void to_query_frame(const ccd_tool *ct, const double y[3], ccd_vec3_t *out)
{
    const double inv = 1.0 / ct->t->size;
    ccdVec3Set(out, (y[0] - ct->query[0]) * inv, (y[1] - ct->query[1]) * inv,
               (y[2] - ct->query[2]) * inv);
}

static void tool_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    const double d[3] = {ccdVec3X(dir), ccdVec3Y(dir), ccdVec3Z(dir)};
    ccd_tool *ct = (ccd_tool *)(void *)obj; /* libccd passes our object back as const */
    double p[3];
    if (ct->supports_left-- <= 0) { /* spent: the point itself, which stops EPA's loop */
        ct->spent = 1;
        ccdVec3Set(out, 0.0, 0.0, 0.0);
        return;
    }
    support_point(ct, d, p);
    to_query_frame(ct, p, out);
}

static void tool_center(const void *obj, ccd_vec3_t *out)
{
    const ccd_tool *ct = obj;
    double c[3];
    centre(ct, c);
    to_query_frame(ct, c, out);
}

static void point_at_origin(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    (void)obj, (void)dir;
    ccdVec3Set(out, 0.0, 0.0, 0.0);
}

static void origin(const void *obj, ccd_vec3_t *out)
{
    (void)obj;
    ccdVec3Set(out, 0.0, 0.0, 0.0);
}

/* An answer of libccd worth taking: status 0 within the budget, finite, depth >= 0, a direction. */
static int usable(const ccd_tool *ct, int rc, double depth, const ccd_vec3_t *dir)
{
    const double n2 = ccdVec3Len2(dir);
    return rc == 0 && !ct->spent && fbf__is_finite(depth) && depth >= 0.0 &&
           fbf__is_finite(n2) && n2 > 0.0;
}

/* How deep x is inside the shape (libccd EPA, MPR as the fallback), each query with a fresh
 * budget of support calls. */
static fbf_status penetration(ccd_tool *ct, const double x[3], double *phi, double n[3])
{
    ccd_t ccd;
    ccd_real_t depth = 0.0;
    ccd_vec3_t dir, pos;
    double len;
    int rc;
    CCD_INIT(&ccd);
    ccd.support1 = tool_support, ccd.support2 = point_at_origin;
    ccd.center1 = tool_center, ccd.center2 = origin;
    ccd.max_iterations = 500;
    ccd.mpr_tolerance = ccd.dist_tolerance = 1e-10; /* of the size */
    /* EPA's tolerance bounds squared lengths: a new support point within sqrt(1e-14) of the
     * polytope ends it. On smooth support shapes MPR's 1e-10 leaves the depths, and the contact
     * forces, far from the closed forms'; 1e-14 brings them close, and a tighter one costs much
     * more on support boxes for little (docs/contact.md, "Distance queries"). */
    ccd.epa_tolerance = 1e-14;
    ccdVec3Set(&dir, 0.0, 0.0, 0.0);
    ct->query = x, ct->supports_left = SUPPORT_BUDGET, ct->spent = 0;
    rc = ccdGJKPenetration(ct, ct, &ccd, &depth, &dir, &pos);
    if (rc == -2) return FBF_E_NOMEM;
    if (!ct->bad && rc == 0 && !usable(ct, rc, depth, &dir)) { /* EPA failed: MPR */
        ct->supports_left = SUPPORT_BUDGET, ct->spent = 0;
        rc = ccdMPRPenetration(ct, ct, &ccd, &depth, &dir, &pos);
    }
    if (ct->bad || !usable(ct, rc, depth, &dir)) return FBF_E_NOT_FINITE; /* (rc -1: touching) */
    if (depth <= 1e-9) return FBF_E_NOT_FINITE; /* on the surface: dir is noise */
    len = sqrt(ccdVec3Len2(&dir));
    n[0] = ccdVec3X(&dir) / len, n[1] = ccdVec3Y(&dir) / len, n[2] = ccdVec3Z(&dir) / len;
    *phi = -depth * ct->t->size;
    return FBF_OK;
}

/* A point on the surface (or where libccd gives no usable depth: on a face EPA's direction is
 * NaN, docs/contact.md): its distance from just outside, x moved out from the centre by 1e-6
 * (up to 1e-3) of the size. */
static fbf_status from_just_outside(ccd_tool *ct, const double x[3], double *phi, double n[3])
{
    double c[3], r = 0.0, y[3], step;
    int d, inside = 1;
    centre(ct, c);
    for (d = 0; d < 3; d++) r += (x[d] - c[d]) * (x[d] - c[d]);
    r = sqrt(r);
    if (!(r > 0.0)) return FBF_E_NOT_FINITE;
    /* 1e-6 of the size first (GJK resolves its normal to ~1e-16 size / step); a point deeper
     * than that but shallower than EPA resolves (a smooth support's EPA stops some 1e-7 of the
     * size short at its tolerance below) needs a longer step, up to 1e-3 */
    for (step = 1e-6 * ct->t->size; inside && step <= 1e-3 * ct->t->size; step *= 10.0) {
        for (d = 0; d < 3; d++) y[d] = x[d] + step * (x[d] - c[d]) / r;
        *phi = gjk_distance(ct, y, n, &inside);
        if (ct->bad) return FBF_E_NOT_FINITE;
    }
    for (d = 0; d < 3; d++) *phi -= n[d] * (y[d] - x[d]); /* back to x along the normal */
    return inside ? FBF_E_NOT_FINITE : FBF_OK;
}

/* EPA and MPR fail on the line through the centre of a symmetric shape (danfis/libccd#25, #55;
 * docs/contact.md): the depth of a point moved off it by 1e-7 of the size, carried back along
 * the normal. */
static fbf_status off_the_line(ccd_tool *ct, const double x[3], double *phi, double n[3])
{
    const double step = 1e-7 * ct->t->size;
    static const double dir[3] = {0.5773502691896258, 0.5773502691896258, 0.5773502691896258};
    double y[3];
    fbf_status st;
    int d;
    for (d = 0; d < 3; d++) y[d] = x[d] + step * dir[d];
    if ((st = penetration(ct, y, phi, n)) != FBF_OK) return st;
    for (d = 0; d < 3; d++) *phi -= n[d] * (y[d] - x[d]);
    return FBF_OK;
}

static fbf_status by_support(const fbf__tool *t, const double x[3], double *phi, double n[3])
{
    ccd_tool ct;
    fbf_status st;
    int inside;
    ct.t = t;
    ct.bad = 0;
    ct.query = x;
    ct.spent = ct.supports_left = 0;
    n[0] = n[1] = 0.0, n[2] = 1.0;
    *phi = gjk_distance(&ct, x, n, &inside);
    if (ct.bad) return FBF_E_NOT_FINITE;
    if (!inside) return FBF_OK;
    st = penetration(&ct, x, phi, n);
    if (st == FBF_E_NOT_FINITE && !ct.bad) st = off_the_line(&ct, x, phi, n);
    return st == FBF_E_NOT_FINITE && !ct.bad ? from_just_outside(&ct, x, phi, n) : st;
}

fbf_status fbf__tool_distance(const fbf__tool *t, const double x[3], double margin, double *phi,
                              double n[3])
{
    double q[3], nl[3];
    (void)margin; /* every shape answers exactly at any distance */
    if (t->def.shape == FBF_TOOL_PLANE) {
        /* the frame's z alone, the same bits as closed_form's: the contact's sweeps ask this of
         * every vertex several times an increment */
        const double r[3] = {x[0] - t->pos[0], x[1] - t->pos[1], x[2] - t->pos[2]};
        int i;
        *phi = t->R[2] * r[0] + t->R[5] * r[1] + t->R[8] * r[2];
        for (i = 0; i < 3; i++) /* to_body of (0, 0, 1), written out (the same products) */
            n[i] = t->R[3 * i] * 0.0 + t->R[3 * i + 1] * 0.0 + t->R[3 * i + 2] * 1.0;
        return FBF_OK;
    }
    if (t->def.shape == FBF_TOOL_HULL || t->def.shape == FBF_TOOL_SUPPORT)
        return by_support(t, x, phi, n);
    fbf__tool_to_frame(t, x, q);
    *phi = closed_form(t, q, nl);
    to_body(t, nl, n);
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * Validation.
 */

static int all_positive(const double *v, int n)
{
    int k;
    for (k = 0; k < n; k++)
        if (!(v[k] > 0.0) || !fbf__is_finite(v[k])) return 0;
    return 1;
}

/* The points span 3D: some four are not in one plane (relative to their extent). */
static int spans_3d(const double *p, int count)
{
    double best = 0.0, extent = 0.0, e1[3], e2[3], nrm[3];
    int k, far = 1, third = 2, d;
    for (k = 1; k < count; k++) { /* the farthest from p0, then the farthest from that line */
        double r2 = 0.0;
        for (d = 0; d < 3; d++) r2 += (p[3 * k + d] - p[d]) * (p[3 * k + d] - p[d]);
        if (r2 > extent) extent = r2, far = k;
    }
    extent = sqrt(extent);
    if (!(extent > 0.0)) return 0;
    for (d = 0; d < 3; d++) e1[d] = p[3 * far + d] - p[d];
    for (k = 1; k < count; k++) {
        double c[3], c2;
        for (d = 0; d < 3; d++) e2[d] = p[3 * k + d] - p[d];
        fbf__vec3_cross(e1, e2, c);
        c2 = fbf__vec3_dot(c, c);
        if (c2 > best) best = c2, third = k;
    }
    if (!(sqrt(best) > 1e-9 * extent * extent)) return 0; /* all on one line */
    for (d = 0; d < 3; d++) e2[d] = p[3 * third + d] - p[d];
    fbf__vec3_cross(e1, e2, nrm);
    for (k = 1; k < count; k++) {
        double h = 0.0;
        for (d = 0; d < 3; d++) h += nrm[d] * (p[3 * k + d] - p[d]);
        if (fabs(h) > 1e-9 * sqrt(best) * extent) return 1;
    }
    return 0;
}

static fbf_status check_shape(const fbf_tool_def *d, char *err, size_t size)
{
    int k;
    switch (d->shape) {
    case FBF_TOOL_PLANE: return FBF_OK;
    case FBF_TOOL_BOX:
        if (all_positive(d->half_extents, 3)) return FBF_OK;
        fbf__message(err, size, "box half_extents (%g, %g, %g): each must be finite and > 0",
                     d->half_extents[0], d->half_extents[1], d->half_extents[2]);
        return FBF_E_INVALID_ARGUMENT;
    case FBF_TOOL_SPHERE: case FBF_TOOL_CAPSULE: case FBF_TOOL_CYLINDER:
        if (all_positive(&d->radius, 1) &&
            (d->shape == FBF_TOOL_SPHERE || all_positive(&d->half_length, 1)))
            return FBF_OK;
        fbf__message(err, size, "radius = %g, half_length = %g: must be finite and > 0",
                     d->radius, d->half_length);
        return FBF_E_INVALID_ARGUMENT;
    case FBF_TOOL_HULL:
        if (!d->points || d->point_count < 4) {
            fbf__message(err, size, "a hull needs points and point_count >= 4 (got %d)",
                         d->point_count);
            return FBF_E_INVALID_ARGUMENT;
        }
        for (k = 0; k < 3 * d->point_count; k++)
            if (!fbf__is_finite(d->points[k])) {
                fbf__message(err, size, "hull point %d is not finite", k / 3);
                return FBF_E_NOT_FINITE;
            }
        if (spans_3d(d->points, d->point_count)) return FBF_OK;
        fbf__message(err, size, "the hull's %d points lie in one plane (or on one line)",
                     d->point_count);
        return FBF_E_INVALID_ARGUMENT;
    case FBF_TOOL_SUPPORT:
        if (d->support) return FBF_OK;
        fbf__message(err, size, "a SUPPORT tool needs its support function");
        return FBF_E_INVALID_ARGUMENT;
    }
    fbf__message(err, size, "shape %d is not an fbf_tool_shape", (int)d->shape);
    return FBF_E_INVALID_ARGUMENT;
}

fbf_status fbf__tool_check(const fbf_tool_def *d, char *err, size_t size)
{
    fbf_status st = check_shape(d, err, size);
    int k;
    if (st != FBF_OK) return st;
    for (k = 0; k < 3; k++)
        if (!fbf__is_finite(d->position[k]) || !fbf__is_finite(d->center[k])) {
            fbf__message(err, size, "the tool's position or centre is not finite");
            return FBF_E_NOT_FINITE;
        }
    if (!fbf__quat_ok(d->rotation)) {
        fbf__message(err, size, "rotation (%g, %g, %g, %g) is not a unit quaternion (to 1e-6)",
                     d->rotation[0], d->rotation[1], d->rotation[2], d->rotation[3]);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (d->friction != FBF_FRICTION_NONE && d->friction != FBF_FRICTION_STICK) {
        fbf__message(err, size, "friction %d is not an fbf_friction", (int)d->friction);
        return FBF_E_INVALID_ARGUMENT;
    }
    return FBF_OK;
}
