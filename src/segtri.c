/* Segment-triangle intersection: the plane-first test and the tolerance region of segtri.h. */
#include "segtri.h"
#include "vec3.h"

#include <float.h>
#include <math.h>
#include <string.h>

static double max_abs_coordinate(const double *a, const double *b, const double *c)
{
    double m = 0;
    int k;
    for (k = 0; k < 3; k++) {
        if (fabs(a[k]) > m) m = fabs(a[k]);
        if (fabs(b[k]) > m) m = fabs(b[k]);
        if (fabs(c[k]) > m) m = fabs(c[k]);
    }
    return m;
}

/* Edge normals m and corner bisectors u of a non-degenerate triangle with unit normal t->n. */
static void set_edges_and_corners(const double *v[3], fbf__segtri *t)
{
    double e[3][3]; /* unit edge directions v0->v1, v1->v2, v2->v0 */
    int k;
    for (k = 0; k < 3; k++) {
        fbf__vec3_sub(v[(k + 1) % 3], v[k], e[k]);
        fbf__vec3_normalise(e[k]);
        fbf__vec3_cross(t->n, e[k], t->m[k]); /* n x e points inside for a CCW triangle */
        fbf__vec3_normalise(t->m[k]);
        t->md[k] = fbf__vec3_dot(t->m[k], v[k]);
    }
    for (k = 0; k < 3; k++) {
        const double *out_edge = e[k], *in_edge = e[(k + 2) % 3]; /* v_k -> v_k+1, v_k-1 -> v_k */
        int d;
        /* The inside bisector at v_k is out_edge - in_edge; the bevel uses its opposite. */
        for (d = 0; d < 3; d++) t->u[k][d] = in_edge[d] - out_edge[d];
        fbf__vec3_normalise(t->u[k]);
        t->ud[k] = fbf__vec3_dot(t->u[k], v[k]);
    }
}

void fbf__segtri_prepare(const double a[3], const double b[3], const double c[3], fbf__segtri *t)
{
    const double *v[3];
    double ab[3], bc[3], ca[3], ac[3], longest, area2;
    v[0] = a;
    v[1] = b;
    v[2] = c;
    memset(t, 0, sizeof *t);
    fbf__vec3_sub(b, a, ab);
    fbf__vec3_sub(c, b, bc);
    fbf__vec3_sub(a, c, ca);
    fbf__vec3_sub(c, a, ac);
    longest = sqrt(
        fmax(fbf__vec3_dot(ab, ab), fmax(fbf__vec3_dot(bc, bc), fbf__vec3_dot(ca, ca))));
    t->tol = FBF__SEGTRI_EPS * longest + 16 * DBL_EPSILON * max_abs_coordinate(a, b, c);
    fbf__vec3_cross(ab, ac, t->n);
    area2 = fbf__vec3_normalise(t->n);
    if (!(area2 > 64 * DBL_EPSILON * longest * longest)) {
        t->degenerate = 1;
        return;
    }
    t->nd = fbf__vec3_dot(t->n, a);
    set_edges_and_corners(v, t);
}

/* Keeps the t of [*lo, *hi] with g0 + t g1 >= bound; returns 0 when none is left. */
static int clip(double g0, double g1, double bound, double *lo, double *hi)
{
    if (g1 > 0) {
        double s = (bound - g0) / g1;
        if (s > *lo) *lo = s;
    } else if (g1 < 0) {
        double s = (bound - g0) / g1;
        if (s < *hi) *hi = s;
    } else if (g0 < bound) {
        return 0;
    }
    return *lo <= *hi;
}

/* Clips [*lo, *hi] to the edge and corner planes of R(T) (segtri.h). */
static int clip_in_plane(const fbf__segtri *t, const double *p, const double *d, double *lo,
                         double *hi)
{
    int k;
    for (k = 0; k < 3; k++) {
        if (!clip(fbf__vec3_dot(t->m[k], p) - t->md[k], fbf__vec3_dot(t->m[k], d), -t->tol, lo,
                  hi))
            return 0;
    }
    for (k = 0; k < 3; k++) { /* u . X - ud <= tol, written as -(u . X - ud) >= -tol */
        if (!clip(t->ud[k] - fbf__vec3_dot(t->u[k], p), -fbf__vec3_dot(t->u[k], d), -t->tol, lo,
                  hi))
            return 0;
    }
    return 1;
}

int fbf__segtri_hits(const fbf__segtri *t, const double p[3], const double q[3])
{
    double hp = fbf__segtri_height(t, p), hq = fbf__segtri_height(t, q), tol = t->tol;
    double d[3], len2, lo, hi;
    /* Plane first: both ends beyond tol on one side (the common case) cannot hit. */
    if (fbf__segtri_one_side(t, hp, hq) || t->degenerate) return 0;
    fbf__vec3_sub(q, p, d);
    len2 = fbf__vec3_dot(d, d);
    if (!(len2 > 0)) return 0;
    lo = 2 * tol / sqrt(len2); /* the end points and what lies within 2 tol of them are out */
    hi = 1 - lo;
    if (!(lo <= hi)) return 0;
    /* Within the slab |h| <= tol: h(t) = hp + t (hq - hp). */
    if (!clip(hp, hq - hp, -tol, &lo, &hi)) return 0;
    if (!clip(-hp, hp - hq, -tol, &lo, &hi)) return 0;
    return clip_in_plane(t, p, d, &lo, &hi);
}

int fbf__segment_hits_triangle(const double p[3], const double q[3], const double a[3],
                               const double b[3], const double c[3])
{
    fbf__segtri t;
    fbf__segtri_prepare(a, b, c, &t);
    return fbf__segtri_hits(&t, p, q);
}

void fbf__segtri_box(const double a[3], const double b[3], const double c[3],
                     const fbf__segtri *t, double lo[3], double hi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = fmin(a[k], fmin(b[k], c[k])) - 2 * t->tol;
        hi[k] = fmax(a[k], fmax(b[k], c[k])) + 2 * t->tol;
    }
}
