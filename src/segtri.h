/* Segment-triangle intersection for fiber culling (docs/method.md, "Concave objects", rule 2: a
 * fiber s_i s_j is dropped when it crosses a triangle not touching i or j).
 *
 * Method: a plane-first test in the manner of Chirkov (2005): the two end points are classified
 * against the triangle's plane first (two dot products reject almost every segment of the culling
 * queries), and only segments that reach the plane are examined further. Instead of Chirkov's
 * signed-volume edge tests (or Moller-Trumbore's barycentric u, v, t, whose tolerances are not
 * distances and whose parallel case needs a separate coplanar path), the survivors are clipped in
 * the segment parameter t against the eight planes that bound the triangle's tolerance region.
 * One path then handles crossing, touching, grazing and coplanar segments alike.
 *
 * The rule. Let tol = FBF__SEGTRI_EPS * (longest edge) + 16 DBL_EPSILON * (largest |coordinate|
 * of a, b, c); the second term only matters for a triangle tiny against its distance from the
 * origin, where it keeps tol above the rounding of the coordinates. The tolerance region R(T) is
 * the set of X with
 *   |n . (X - a)| <= tol                  (within tol of the plane; n the unit normal),
 *   m_e . (X - v_e) >= -tol, e = 0, 1, 2  (inside each edge moved out by tol in the plane; m_e the
 *                                          unit in-plane normal of edge e pointing inside),
 *   u_k . (X - v_k) <= tol, k = 0, 1, 2   (a bevel at each corner; u_k the unit outward bisector),
 * which contains every point within distance tol of the closed triangle and lies within sqrt(3) tol
 * of it, whatever the triangle's shape (the bevels keep sharp corners from reaching out).
 * The segment hits the triangle when some point X = p + t (q - p) with 0 <= t <= 1 and at a
 * distance of at least 2 tol from both p and q lies in R(T). So:
 *   - a segment crossing the interior: hit;
 *   - touching counts: passing through (or within tol of) an edge or a corner is a hit, so a
 *     segment through a mesh edge or vertex never slips between two neighbouring triangles;
 *   - lying in the plane (within tol) and overlapping the triangle: hit (a fiber grazing the
 *     surface); coplanar but disjoint: no hit;
 *   - parallel to the plane at a distance above tol, beside the triangle, or ending before the
 *     plane: no hit;
 *   - the end points are excluded (the fiber's ends are mesh vertices): a segment ending on the
 *     triangle does not hit it when it leaves at more than 30 degrees to the plane (its part within
 *     2 tol of the end is ignored, and beyond that it is more than tol away); a shallower one runs
 *     within tol of the triangle for longer and counts as touching. In the culling such ends only
 *     occur at triangles incident to the fiber's vertices, which the caller skips;
 *   - a segment shorter than 4 tol (in particular a point) never hits;
 *   - a degenerate triangle (|(b - a) x (c - a)| <= 64 DBL_EPSILON * longest edge^2, corners
 *     collinear up to rounding) is never hit; its neighbours' tolerance regions cover it.
 * Inputs must be finite (the culling checks them); the result is deterministic. */
#ifndef FBF_SEGTRI_H
#define FBF_SEGTRI_H

#include "vec3.h"

/* Relative tolerance: tol is this times the triangle's longest edge (see above). */
#define FBF__SEGTRI_EPS 1e-9

/* A triangle prepared for many segment tests. */
typedef struct fbf__segtri {
    double n[3];     /* unit normal, (b - a) x (c - a) normalised (outward for a CCW face) */
    double nd;       /* n . a */
    double m[3][3];  /* in-plane unit normal of edge a->b, b->c, c->a, pointing inside */
    double md[3];    /* m[e] . (start of edge e) */
    double u[3][3];  /* in-plane unit outward bisector at a, b, c */
    double ud[3];    /* u[k] . (corner k) */
    double tol;      /* the distance tolerance above */
    int degenerate;  /* 1: never hit */
} fbf__segtri;

/* Height of x above the prepared triangle's plane, n . x - n . a, computed exactly as
 * fbf__segtri_hits computes it. */
static inline double fbf__segtri_height(const fbf__segtri *t, const double x[3])
{
    return fbf__vec3_dot(t->n, x) - t->nd;
}

/* The plane-first rejection of fbf__segtri_hits: 1 when heights hp and hq (fbf__segtri_height of
 * the two end points) are both beyond tol on the same side, and the segment cannot hit. */
static inline int fbf__segtri_one_side(const fbf__segtri *t, double hp, double hq)
{
    return (hp > t->tol && hq > t->tol) || (hp < -t->tol && hq < -t->tol);
}

/* Fills *t for the triangle (a, b, c). */
void fbf__segtri_prepare(const double a[3], const double b[3], const double c[3], fbf__segtri *t);

/* 1 when segment pq hits the prepared triangle by the rule above, else 0. */
int fbf__segtri_hits(const fbf__segtri *t, const double p[3], const double q[3]);

/* The same for an unprepared triangle: fbf__segtri_prepare then fbf__segtri_hits (so both give
 * the same answer, bit for bit). */
int fbf__segment_hits_triangle(const double p[3], const double q[3], const double a[3],
                               const double b[3], const double c[3]);

/* An axis-aligned box holding R(T): the triangle's box grown by 2 tol on every side (R(T) lies
 * within sqrt(3) tol of the triangle). Callers that prune with it add their own rounding margin. */
void fbf__segtri_box(const double a[3], const double b[3], const double c[3],
                     const fbf__segtri *t, double lo[3], double hi[3]);

#endif
