/* Inverted triangles and runaway vertices after an increment (step_checks.h). */
#include "step_checks.h"

#include "common.h"
#include "vec3.h"

#include <math.h>

#define FBF__PI 3.14159265358979323846

/* The face other than k whose edge runs b -> a (the partner of edge a -> b of k), or -1. */
static int partner(const fbf_paper *p, int k, int a, int b)
{
    int kk;
    for (kk = 1; kk <= p->NFacesSharingVertex[a]; kk++) {
        const int f = p->Shared[a][kk];
        int e;
        if (f == k) continue;
        for (e = 1; e <= 3; e++)
            if (p->V[e][f] == b && p->V[e % 3 + 1][f] == a) return f - 1;
    }
    return -1;
}

fbf_status fbf__face_neighbours(const fbf_paper *p, const fbf_allocator *a, int **out)
{
    int *n = fbf__calloc(a, 3 * (size_t)p->NFaces, sizeof *n);
    int k, e;
    *out = n;
    if (!n) return FBF_E_NOMEM;
    for (k = 1; k <= p->NFaces; k++)
        for (e = 0; e < 3; e++) {
            n[3 * (k - 1) + e] = partner(p, k, p->V[e + 1][k], p->V[(e + 1) % 3 + 1][k]);
            if (n[3 * (k - 1) + e] < 0) return FBF_E_BAD_MESH;
        }
    return FBF_OK;
}

static void area_vector(double *const A[3], int k, double out[3])
{
    out[0] = A[0][k];
    out[1] = A[1][k];
    out[2] = A[2][k];
}

/* The bending angle across the edge a -> b between faces of area vectors ak and aj:
 * atan2(e . (ak x aj) / |e|, ak . aj), e = b - a. 0: the faces are flat; +-pi: they lie on
 * each other. y, x: its sine and cosine up to the positive factor |ak| |aj|. */
static void bending(const double ak[3], const double aj[3], const double e[3], double *y,
                    double *x)
{
    double c[3];
    fbf__vec3_cross(ak, aj, c);
    *y = fbf__vec3_dot(c, e) / fbf__vec3_norm(e);
    *x = fbf__vec3_dot(ak, aj);
}

static void edge_at(double *const pos[3], int a, int b, double e[3])
{
    int d;
    for (d = 0; d < 3; d++) e[d] = pos[d][b] - pos[d][a];
}

static void corner(double *const pos[3], int i, double out[3])
{
    out[0] = pos[0][i];
    out[1] = pos[1][i];
    out[2] = pos[2][i];
}

/* Face k's area at rest, and its longest edge's squared length. */
static double rest_area(const fbf_paper *p, double *const rest[3], int k, double *longest2)
{
    double c[3][3], A[3];
    int i;
    *longest2 = 0.0;
    for (i = 0; i < 3; i++) corner(rest, p->V[i + 1][k], c[i]);
    for (i = 0; i < 3; i++) {
        double e[3];
        edge_at(rest, p->V[i + 1][k], p->V[(i + 1) % 3 + 1][k], e);
        if (fbf__vec3_dot(e, e) > *longest2) *longest2 = fbf__vec3_dot(e, e);
    }
    fbf__triangle_area_vector(c[0], c[1], c[2], A);
    return fbf__vec3_norm(A);
}

/* Face k (1-based) was a sliver at rest: its height over its longest edge under
 * FBF__SLIVER of that edge. */
#define FBF__SLIVER 0.05
static int sliver_at_rest(const fbf_paper *p, double *const rest[3], int k)
{
    double longest2;
    const double area = rest_area(p, rest, k, &longest2);
    return 2.0 * area < FBF__SLIVER * longest2; /* height = 2 area / edge */
}

/* Face k (1-based) turned over within the increment (its normal by 90 degrees or more) and was
 * no sliver at rest. */
static int flipped(const fbf_paper *p, double *const now[3], double *const start[3],
                   double *const rest[3], int k)
{
    double a[3], b[3];
    area_vector(now, k, a);
    area_vector(start, k, b);
    return !(fbf__vec3_dot(a, b) > 0.0) && !sliver_at_rest(p, rest, k);
}

/* One shared edge a -> b of faces k and j (1-based): the sine and cosine of its bending angle
 * at the increment's start (y0, x0) and now (y, x), up to positive factors. */
typedef struct hinge {
    int k, j, a, b;
    double y0, x0, y, x;
} hinge;

static void bend_hinge(hinge *h, double *const area[3], double *const pos[3], double *y,
                       double *x)
{
    double ak[3], aj[3], e[3];
    area_vector(area, h->k, ak);
    area_vector(area, h->j, aj);
    edge_at(pos, h->a, h->b, e);
    bending(ak, aj, e, y, x);
}

static double wrap(double t)
{
    if (t > FBF__PI) return t - 2.0 * FBF__PI;
    if (t < -FBF__PI) return t + 2.0 * FBF__PI;
    return t;
}

/* The winding after the increment: `winding` counts how often the bending angle has crossed
 * +-pi (where the two faces lie on each other) since rest, signed. The angle is taken to change
 * by less than pi within an increment, so it can cross +-pi only where its sine changes sign.
 * *past: how far the angle is past the fold now (0 for winding 0). */
static int wind(const hinge *h, int winding, double *past)
{
    double t0, t;
    *past = 0.0;
    if ((h->y0 > 0.0) == (h->y > 0.0) && winding == 0) return 0; /* the common case */
    t0 = atan2(h->y0, h->x0);
    t = atan2(h->y, h->x);
    if (t0 + wrap(t - t0) > FBF__PI) winding++;
    if (t0 + wrap(t - t0) < -FBF__PI) winding--;
    if (winding != 0) *past = fabs(t + 2.0 * FBF__PI * winding) - FBF__PI;
    return winding;
}

/* The hinge's faces, both of fair shape at rest, are folded through each other beyond the
 * margin: the lower of their rest heights over the edge, turned `past` beyond the other's
 * plane, reaches more than FBF__SLIVER of the edge's rest length past it (all of that height
 * once past by 90 degrees or more), or they wound through each other more than once. A sliver's
 * normal is no measure of its place (a move of its apex by its height, under FBF__SLIVER of its
 * longest edge, turns it over), so hinges with a sliver at rest are not tested: its vertices are
 * its fair neighbours', which are. */
static int folded(const fbf_paper *p, double *const rest[3], const hinge *h, int winding,
                  double past)
{
    double lk, lj, e[3], ak, aj;
    const double reach = past < 0.5 * FBF__PI ? sin(past) : 1.0;
    if (winding == 0 || sliver_at_rest(p, rest, h->k) || sliver_at_rest(p, rest, h->j))
        return 0;
    ak = rest_area(p, rest, h->k, &lk);
    aj = rest_area(p, rest, h->j, &lj);
    if (winding > 1 || winding < -1) return 1;
    edge_at(rest, h->a, h->b, e);
    return !(2.0 * (ak < aj ? ak : aj) * reach <= FBF__SLIVER * fbf__vec3_dot(e, e));
}

int fbf__first_inverted_face(const fbf_paper *p, const int *neighbours, double *const rest[3],
                             double *const start[3], double *const start_pos[3],
                             const signed char *winding, signed char *next)
{
    double *const now[3] = {p->PerpendicularFaceX, p->PerpendicularFaceY,
                            p->PerpendicularFaceZ};
    double *const pos[3] = {p->X, p->Y, p->Z};
    int k, e;
    for (k = 1; k <= p->NFaces; k++)
        if (flipped(p, now, start, rest, k)) return k;
    for (k = 1; k <= p->NFaces; k++)
        for (e = 0; e < 3; e++) {
            const int at = 3 * (k - 1) + e;
            hinge h;
            double past;
            h.k = k;
            h.j = neighbours[at] + 1;
            if (h.j < k) continue; /* each edge once, from its lower face */
            h.a = p->V[e + 1][k];
            h.b = p->V[(e + 1) % 3 + 1][k];
            bend_hinge(&h, start, start_pos, &h.y0, &h.x0);
            bend_hinge(&h, now, pos, &h.y, &h.x);
            next[at] = (signed char)wind(&h, winding[at], &past);
            if (folded(p, rest, &h, next[at], past)) return k; /* folded through face j */
        }
    return 0;
}

/* Face k's area vector (1-based) from positions pos[d][i], as the geometry computes it. */
static void area_at(const fbf_paper *p, double *const pos[3], int k, double out[3])
{
    double c[3][3];
    int i;
    for (i = 0; i < 3; i++) corner(pos, p->V[i + 1][k], c[i]);
    fbf__triangle_area_vector(c[0], c[1], c[2], out);
}

/* The hinge across edge e of face k seen from its lower face: *at its winding index. */
static hinge hinge_of(const fbf_paper *p, const int *neighbours, int k, int e, int *at)
{
    hinge h;
    int lo = k, el = e, j = neighbours[3 * (k - 1) + e] + 1, q;
    if (j < k) { /* from j: its edge whose partner is k */
        for (q = 0; q < 3 && neighbours[3 * (j - 1) + q] != k - 1; q++) continue;
        lo = j, el = q, j = k;
    }
    h.k = lo;
    h.j = j;
    h.a = p->V[el + 1][lo];
    h.b = p->V[(el + 1) % 3 + 1][lo];
    *at = 3 * (lo - 1) + el;
    return h;
}

static void bend_from(const fbf_paper *p, hinge *h, double *const pos[3], double *y, double *x)
{
    double ak[3], aj[3], e[3];
    area_at(p, pos, h->k, ak);
    area_at(p, pos, h->j, aj);
    edge_at(pos, h->a, h->b, e);
    bending(ak, aj, e, y, x);
}

int fbf__first_inverted_face_among(const fbf_paper *p, const int *neighbours,
                                   double *const rest[3], double *const start_pos[3],
                                   const signed char *winding, const int *faces, int count,
                                   const int *seen, int stamp, fbf__winding_changes *out)
{
    double *const pos[3] = {p->X, p->Y, p->Z};
    int first = 0, q, e;
    out->count = 0;
    for (q = 0; q < count; q++) {
        const int k = faces[q];
        double a[3], s[3];
        area_at(p, pos, k, a);
        area_at(p, start_pos, k, s);
        if (!(fbf__vec3_dot(a, s) > 0.0) && !sliver_at_rest(p, rest, k) && (!first || k < first))
            first = k;
    }
    if (first) return first;
    for (q = 0; q < count; q++)
        for (e = 0; e < 3; e++) {
            const int k = faces[q], j = neighbours[3 * (k - 1) + e] + 1;
            int at, next;
            double past;
            hinge h;
            if (seen[j] == stamp && j < k) continue; /* both checked: once, from the lower */
            h = hinge_of(p, neighbours, k, e, &at);
            bend_from(p, &h, start_pos, &h.y0, &h.x0);
            bend_from(p, &h, pos, &h.y, &h.x);
            next = wind(&h, winding[at], &past);
            if (next != winding[at]) {
                out->at[out->count] = at;
                out->to[out->count++] = (signed char)next;
            }
            if (folded(p, rest, &h, next, past) && (!first || h.k < first)) first = h.k;
        }
    return first;
}

int fbf__furthest_moved(const fbf_paper *p, double *const start[3], double *moved)
{
    const double *s[3] = {p->X, p->Y, p->Z};
    double worst = -1.0;
    int i, d, at = 1;
    for (i = 1; i <= p->NVertex; i++) {
        double r2 = 0.0;
        for (d = 0; d < 3; d++) r2 += (s[d][i] - start[d][i]) * (s[d][i] - start[d][i]);
        if (!(r2 <= worst)) {
            worst = r2;
            at = i;
        }
    }
    *moved = sqrt(worst);
    return at;
}
