/* Fiber culling for concave objects (docs/method.md, "Concave objects"): the segment-triangle test
 * (src/segtri.c), the BVH (src/bvh.c), the culling itself (src/cull.c) and the torus generator
 * (src/mesh_torus.c). FBF_LONG_TESTS=1 adds the brute-force comparisons on malleus.obj and
 * spot.obj (about 20 s and 110 s at -O2). */
#include "fiberfluid.h"
#include "helpers.h"
#include "suites.h"

#include "bvh.h"
#include "cull.h"
#include "fiberfluid.h"
#include "segtri.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

#if defined(__SANITIZE_ADDRESS__)
#define UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UNDER_ASAN 1
#endif
#endif
#ifndef UNDER_ASAN
#define UNDER_ASAN 0
#endif

/* ---- helpers --------------------------------------------------------------------------------- */

/* splitmix64: a deterministic generator for the random tests. */
static uint64_t next_u64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

/* Uniform in [lo, hi). */
static double uniform(uint64_t *s, double lo, double hi)
{
    return lo + (hi - lo) * (double)(next_u64(s) >> 11) * (1.0 / 9007199254740992.0);
}

static void random_point(uint64_t *s, double *x)
{
    int k;
    for (k = 0; k < 3; k++) x[k] = uniform(s, -1, 1);
}

static void set3(double *x, double a, double b, double c)
{
    x[0] = a;
    x[1] = b;
    x[2] = c;
}

static fbf_mesh load_mesh(const char *name)
{
    char path[1024], err[256];
    fbf_mesh m;
    fbf_status st = fbf_mesh_load_obj(test_mesh_path(name, path, sizeof path), NULL, &m, err,
                                      sizeof err);
    ck_assert_msg(st == FBF_OK, "%s: %s", path, err);
    return m;
}

static fbf_mesh torus(double major, double minor, int segments, int rings)
{
    fbf_mesh m;
    ck_assert_int_eq(fbf_mesh_torus(major, minor, segments, rings, NULL, &m), FBF_OK);
    return m;
}

static long all_pairs(const fbf_mesh *m)
{
    return (long)m->vertex_count * (m->vertex_count - 1) / 2;
}

/* The kept bitset of m (malloc'd) and its count. */
static unsigned char *cull(const fbf_mesh *m, int brute_force, long *count)
{
    unsigned char *kept = malloc(fbf__cull_bitset_bytes(m->vertex_count));
    fbf_status st;
    ck_assert_ptr_nonnull(kept);
    st = fbf__cull_fibers(m->vertex_count, m->positions, m->triangle_count, m->triangles, NULL,
                          brute_force, kept, count);
    ck_assert_int_eq(st, FBF_OK);
    return kept;
}

static const double *vert(const fbf_mesh *m, int v) { return m->positions + 3 * v; }

/* ---- segment-triangle: hand cases ------------------------------------------------------------ */

/* The triangle (0,0,0), (1,0,0), (0,1,0) in the plane z = 0, normal +z; its tol is 1e-9 * sqrt 2
 * (plus 16 DBL_EPSILON). */
static const double ta[3] = {0, 0, 0}, tb[3] = {1, 0, 0}, tc[3] = {0, 1, 0};

/* The test with p, q given; also checked with p and q swapped, the corners rotated and the
 * orientation reversed, which must not change the answer. */
static int hits(double px, double py, double pz, double qx, double qy, double qz)
{
    double p[3], q[3];
    int r;
    set3(p, px, py, pz);
    set3(q, qx, qy, qz);
    r = fbf__segment_hits_triangle(p, q, ta, tb, tc);
    ck_assert_int_eq(fbf__segment_hits_triangle(q, p, ta, tb, tc), r);
    ck_assert_int_eq(fbf__segment_hits_triangle(p, q, tb, tc, ta), r);
    ck_assert_int_eq(fbf__segment_hits_triangle(p, q, ta, tc, tb), r);
    return r;
}

START_TEST(test_segtri_crossing)
{
    ck_assert_int_eq(hits(0.25, 0.25, 1, 0.25, 0.25, -1), 1);   /* clean hit */
    ck_assert_int_eq(hits(-1, -1, 1, 1.2, 0.9, -0.5), 1);       /* oblique, through (.47, .27) */
    ck_assert_int_eq(hits(1, 1, 1, 1, 1, -1), 0);               /* beside: x + y = 2 */
    ck_assert_int_eq(hits(-0.1, 0.3, 1, -0.1, 0.3, -1), 0);     /* beside edge x = 0 */
    ck_assert_int_eq(hits(0.25, 0.25, 1, 0.25, 0.25, 0.5), 0);  /* ends before the plane */
    ck_assert_int_eq(hits(0.25, 0.25, -0.5, 0.25, 0.25, -1), 0); /* starts after it */
    ck_assert_int_eq(hits(0.25, 0.25, 1e-6, 0.25, 0.25, 1), 0); /* ends just above it */
}
END_TEST

START_TEST(test_segtri_parallel_and_coplanar)
{
    ck_assert_int_eq(hits(-1, 0.2, 0.1, 2, 0.2, 0.1), 0);     /* parallel, off the plane */
    ck_assert_int_eq(hits(-1, 0.2, 1e-8, 2, 0.2, 1e-8), 0);   /* parallel, 7 tol above */
    ck_assert_int_eq(hits(-1, 0.2, 1e-10, 2, 0.2, 1e-10), 1); /* within tol: grazing */
    ck_assert_int_eq(hits(-1, 0.2, 0, 2, 0.2, 0), 1);         /* coplanar, across */
    ck_assert_int_eq(hits(0.1, 0.1, 0, 0.3, 0.3, 0), 1);      /* coplanar, inside */
    ck_assert_int_eq(hits(-1, 0.5, 0, 0.1, 0.5, 0), 1);       /* coplanar, ending inside */
    ck_assert_int_eq(hits(1, 1, 0, 2, 2, 0), 0);              /* coplanar, disjoint */
    ck_assert_int_eq(hits(1.5, 0, 0, 3, 0, 0), 0);            /* on edge ab's line, beyond b */
    ck_assert_int_eq(hits(-1, 0, 0, 2, 0, 0), 1);             /* along edge ab */
    ck_assert_int_eq(hits(0.5, -0.5, 0, 1.5, 0.5, 0), 1);     /* coplanar through corner b only */
    ck_assert_int_eq(hits(0.5, -0.5 - 1e-6, 0, 1.5, 0.5 - 1e-6, 0), 0); /* 7e-7 beside b */
    /* Slightly tilted, ending just above and below the plane over the triangle. */
    ck_assert_int_eq(hits(-1, 0.2, 5e-10, 2, 0.2, -5e-10), 1);
}
END_TEST

START_TEST(test_segtri_touching)
{
    ck_assert_int_eq(hits(0.5, 0.5, 1, 0.5, 0.5, -1), 1);             /* through edge bc */
    ck_assert_int_eq(hits(0.5 + 1e-6, 0.5 + 1e-6, 1, 0.5 + 1e-6, 0.5 + 1e-6, -1), 0);
    ck_assert_int_eq(hits(0.5 - 1e-6, 0.5 - 1e-6, 1, 0.5 - 1e-6, 0.5 - 1e-6, -1), 1);
    ck_assert_int_eq(hits(0.5 + 5e-10, 0.5 + 5e-10, 1, 0.5 + 5e-10, 0.5 + 5e-10, -1), 1);
    ck_assert_int_eq(hits(0, 1, 1, 0, 1, -1), 1);                     /* through corner c */
    ck_assert_int_eq(hits(0, 1 + 1e-6, 1, 0, 1 + 1e-6, -1), 0);       /* just beyond it */
    ck_assert_int_eq(hits(-1, -1, 1, 1, 1, -1), 1);                   /* diagonally through a */
    ck_assert_int_eq(hits(-1e-6, -1e-6, 1, -1e-6, -1e-6, -1), 0);     /* beside a, 1.4e-6 off */
    /* A sharp corner: the bevel keeps the tolerance region from reaching far past the tip. */
    {
        double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {1, 1e-7, 0};
        double p[3] = {-1e-8, 0, 1}, q[3] = {-1e-8, 0, -1};
        double p2[3] = {-1e-10, 0, 1}, q2[3] = {-1e-10, 0, -1};
        ck_assert_int_eq(fbf__segment_hits_triangle(p, q, a, b, c), 0);
        ck_assert_int_eq(fbf__segment_hits_triangle(p2, q2, a, b, c), 1);
    }
}
END_TEST

START_TEST(test_segtri_ends)
{
    ck_assert_int_eq(hits(0.25, 0.25, 0, 0.25, 0.25, 1), 0);        /* from the interior, up */
    ck_assert_int_eq(hits(0.25, 0.25, 0, 0.6, 0.25, 0.35), 0);      /* leaving at 45 degrees */
    ck_assert_int_eq(hits(0.25, 0.25, 0, 0.25 + 0.5 * cos(10 * PI / 180), 0.25,
                          0.5 * sin(10 * PI / 180)),
                     1); /* at 10 degrees it runs within tol for more than 2 tol: touching */
    ck_assert_int_eq(hits(0.5, 0, 0, 0.5, -0.3, 1), 0);             /* from edge ab */
    ck_assert_int_eq(hits(0, 0, 0, -1, -1, 1), 0);                  /* from corner a */
    ck_assert_int_eq(hits(0.25, 0.25, 1, 0.25, 0.25, 0), 0);        /* ending on the interior */
    ck_assert_int_eq(hits(0.25, 0.25, 0, 0.25, 0.25, 0), 0);        /* a point, on it */
    ck_assert_int_eq(hits(0.25, 0.25, 1, 0.25, 0.25, 1), 0);        /* a point, off it */
    ck_assert_int_eq(hits(0.25, 0.25, 1e-9, 0.25, 0.25, -1e-9), 0); /* shorter than 4 tol */
}
END_TEST

START_TEST(test_segtri_degenerate_triangle)
{
    double a[3] = {0, 0, 0}, b[3] = {1, 1, 1}, c[3] = {2, 2, 2}, p[3] = {1, 1, 2}, q[3] = {1, 1, 0};
    fbf__segtri t;
    ck_assert_int_eq(fbf__segment_hits_triangle(p, q, a, b, c), 0);
    ck_assert_int_eq(fbf__segment_hits_triangle(p, q, a, a, a), 0);
    fbf__segtri_prepare(a, b, c, &t);
    ck_assert_int_eq(t.degenerate, 1);
}
END_TEST

/* Scaling and moving the whole picture changes nothing (tol is relative, with a floor for
 * coordinates far from the origin). */
START_TEST(test_segtri_scale_invariance)
{
    static const double cases[][7] = {
        {0.25, 0.25, 1, 0.25, 0.25, -1, 1},
        {1, 1, 1, 1, 1, -1, 0},
        {0.5, 0.5, 1, 0.5, 0.5, -1, 1},
        {0.5 + 1e-6, 0.5 + 1e-6, 1, 0.5 + 1e-6, 0.5 + 1e-6, -1, 0},
        {-1, 0.2, 0, 2, 0.2, 0, 1},
        {-1, 0.2, 1e-8, 2, 0.2, 1e-8, 0},
        {0, 1, 1, 0, 1, -1, 1},
        {0.25, 0.25, 0, 0.25, 0.25, 1, 0}};
    static const double scales[] = {1e-6, 1e-3, 1, 1e3, 1e6};
    static const double shifts[] = {0, 10, 1e4};
    int c, s, o, k, bad = 0;
    for (c = 0; c < (int)(sizeof cases / sizeof cases[0]); c++)
        for (s = 0; s < 5; s++)
            for (o = 0; o < 3; o++) {
                double p[3], q[3], a[3], b[3], d[3], sc = scales[s], sh = shifts[o] * sc;
                for (k = 0; k < 3; k++) {
                    p[k] = cases[c][k] * sc + sh;
                    q[k] = cases[c][3 + k] * sc + sh;
                    a[k] = ta[k] * sc + sh;
                    b[k] = tb[k] * sc + sh;
                    d[k] = tc[k] * sc + sh;
                }
                bad += fbf__segment_hits_triangle(p, q, a, b, d) != (int)cases[c][6];
            }
    ck_assert_int_eq(bad, 0);
}
END_TEST

/* A segment through an edge or a vertex shared by several triangles hits all of them: no crack. */
START_TEST(test_segtri_no_cracks)
{
    double v[7][3], p[3], q[3];
    int k, bad = 0;
    set3(v[0], 0, 0, 0);
    for (k = 0; k < 6; k++) set3(v[k + 1], cos(k * PI / 3), sin(k * PI / 3), 0.1 * (k % 2));
    set3(p, 0, 0, 1);
    set3(q, 0, 0, -1);
    for (k = 0; k < 6; k++)
        bad += !fbf__segment_hits_triangle(p, q, v[0], v[k + 1], v[(k + 1) % 6 + 1]);
    /* through the midpoint of the spoke to v[1], shared by the first and the last triangle */
    set3(p, 0.5, 0, 1);
    set3(q, 0.5, 0, -1);
    bad += !fbf__segment_hits_triangle(p, q, v[0], v[1], v[2]);
    bad += !fbf__segment_hits_triangle(p, q, v[0], v[6], v[1]);
    ck_assert_int_eq(bad, 0);
}
END_TEST

/* ---- segment-triangle: random cases against an exact oracle ---------------------------------- */

typedef long double ld;

static ld orient(const double *a, const double *b, const double *c, const double *d)
{
    ld u[3], v[3], w[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = (ld)b[k] - a[k];
        v[k] = (ld)c[k] - a[k];
        w[k] = (ld)d[k] - a[k];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

static ld dist_ld(const double *a, const double *b)
{
    ld d0 = (ld)a[0] - b[0], d1 = (ld)a[1] - b[1], d2 = (ld)a[2] - b[2];
    return sqrtl(d0 * d0 + d1 * d1 + d2 * d2);
}

static ld normal_length(const double *a, const double *b, const double *c)
{
    ld u[3], v[3], n[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = (ld)b[k] - a[k];
        v[k] = (ld)c[k] - a[k];
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    return sqrtl(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

/* Does the open segment pq meet the closed triangle abc? Signs of orientations in long double.
 * *clear = 0 when the answer is within margin of changing: an end point closer than margin to the
 * plane, or the line passing closer than margin (times the sine of its angle to the plane) to an
 * edge's line. Away from those ties the tolerance of segtri.h (about 1e-9 here) cannot matter. */
static int oracle(const double *p, const double *q, const double *a, const double *b,
                  const double *c, ld margin, int *clear)
{
    ld n = normal_length(a, b, c), len = dist_ld(p, q);
    ld sp = orient(a, b, c, p), sq = orient(a, b, c, q), e[3];
    const double *v[3];
    int k;
    v[0] = a;
    v[1] = b;
    v[2] = c;
    *clear = n > 1e-3L && fabsl(sp) >= margin * n && fabsl(sq) >= margin * n;
    if (!*clear || (sp > 0) == (sq > 0)) return 0;
    for (k = 0; k < 3; k++) {
        e[k] = orient(p, q, v[k], v[(k + 1) % 3]);
        if (fabsl(e[k]) < margin * len * dist_ld(v[k], v[(k + 1) % 3])) *clear = 0;
    }
    return (e[0] > 0 && e[1] > 0 && e[2] > 0) || (e[0] < 0 && e[1] < 0 && e[2] < 0);
}

/* Segments aimed at a random point of the triangle's plane near the triangle (so about a third
 * hit), or entirely random. */
static void random_segment(uint64_t *s, const double *a, const double *b, const double *c,
                           double *p, double *q)
{
    double u = uniform(s, -0.25, 1), v = uniform(s, -0.25, 1), reach = uniform(s, 0.5, 2), x[3];
    int k;
    random_point(s, p);
    if (next_u64(s) % 4 == 0) {
        random_point(s, q);
        return;
    }
    for (k = 0; k < 3; k++) {
        x[k] = a[k] + u * (b[k] - a[k]) + v * (c[k] - a[k]);
        q[k] = p[k] + reach * (x[k] - p[k]);
    }
}

START_TEST(test_segtri_random_oracle)
{
    long count = UNDER_ASAN ? 100000 : 1000000, n, bad = 0, hit = 0, skipped = 0;
    uint64_t seed = 12345;
    for (n = 0; n < count; n++) {
        double a[3], b[3], c[3], p[3], q[3];
        int clear, expected;
        random_point(&seed, a);
        random_point(&seed, b);
        random_point(&seed, c);
        random_segment(&seed, a, b, c, p, q);
        expected = oracle(p, q, a, b, c, 1e-6L, &clear);
        if (!clear) {
            skipped++;
            continue;
        }
        hit += expected;
        bad += fbf__segment_hits_triangle(p, q, a, b, c) != expected;
    }
    ck_assert_msg(bad == 0, "%ld of %ld disagree with the oracle", bad, count - skipped);
    ck_assert_msg(skipped < count / 20, "%ld of %ld skipped", skipped, count);
    ck_assert_msg(hit > count / 10 && hit < count / 2, "%ld of %ld hit", hit, count);
}
END_TEST

/* ---- BVH ------------------------------------------------------------------------------------- */

/* The triangles of m prepared (malloc'd), for brute force. */
static fbf__segtri *prepare_all(const fbf_mesh *m)
{
    fbf__segtri *t = malloc((size_t)m->triangle_count * sizeof *t + 1);
    int k;
    ck_assert_ptr_nonnull(t);
    for (k = 0; k < m->triangle_count; k++) {
        const int *v = m->triangles + 3 * k;
        fbf__segtri_prepare(vert(m, v[0]), vert(m, v[1]), vert(m, v[2]), &t[k]);
    }
    return t;
}

/* Segment pq against every triangle of m but those touching i or j (-1: none), one by one
 * (fbf__segment_hits_triangle is fbf__segtri_prepare then fbf__segtri_hits). */
static int brute_hits(const fbf_mesh *m, const fbf__segtri *prep, const double *p,
                      const double *q, int i, int j)
{
    int t;
    for (t = 0; t < m->triangle_count; t++) {
        const int *v = m->triangles + 3 * t;
        if (v[0] == i || v[1] == i || v[2] == i || v[0] == j || v[1] == j || v[2] == j) continue;
        if (fbf__segtri_hits(&prep[t], p, q)) return 1;
    }
    return 0;
}

static int box_holds(const double *outer, const double *inner)
{
    int k;
    for (k = 0; k < 3; k++)
        if (inner[k] < outer[k] || inner[k + 3] > outer[k + 3]) return 0;
    return 1;
}

/* The tree's invariants: a permutation of the triangles, children after parents, every box
 * holding its children's boxes or its triangles' R(T) boxes, the depth recorded. */
static void check_tree(const fbf__bvh *b, const fbf_mesh *m)
{
    char *seen = calloc((size_t)b->triangle_count + 1, 1);
    int n, s, bad = 0, leaves = 0;
    ck_assert_ptr_nonnull(seen);
    ck_assert_int_le(b->node_count, 2 * b->triangle_count - 1);
    ck_assert_int_le(b->depth, FBF__BVH_MAX_DEPTH);
    for (s = 0; s < b->triangle_count; s++) {
        bad += b->order[s] < 0 || b->order[s] >= b->triangle_count || seen[b->order[s]]++;
        bad += memcmp(b->corners + 3 * s, m->triangles + 3 * b->order[s], 3 * sizeof(int)) != 0;
    }
    for (n = 0; n < b->node_count; n++) {
        const fbf__bvh_node *nd = &b->nodes[n];
        if (nd->count == 0) {
            bad += nd->first <= n || nd->first + 1 >= b->node_count;
            bad += !box_holds(nd->box, b->nodes[nd->first].box);
            bad += !box_holds(nd->box, b->nodes[nd->first + 1].box);
            continue;
        }
        leaves += nd->count;
        bad += nd->count > FBF__BVH_LEAF;
        for (s = nd->first; s < nd->first + nd->count; s++) {
            const int *c = b->corners + 3 * s;
            double box[6];
            fbf__segtri_box(vert(m, c[0]), vert(m, c[1]), vert(m, c[2]), &b->tris[s], box,
                            box + 3);
            bad += !box_holds(nd->box, box);
        }
    }
    ck_assert_int_eq(bad, 0);
    ck_assert_int_eq(leaves, b->triangle_count);
    free(seen);
}

/* A random point of m's bounding box. */
static void point_in_box(const fbf_mesh *m, uint64_t *seed, double *x)
{
    double lo[3], hi[3];
    int v, k;
    for (k = 0; k < 3; k++) lo[k] = hi[k] = m->positions[k];
    for (v = 1; v < m->vertex_count; v++)
        for (k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], vert(m, v)[k]);
            hi[k] = fmax(hi[k], vert(m, v)[k]);
        }
    for (k = 0; k < 3; k++) x[k] = uniform(seed, lo[k], hi[k]);
}

/* Random segments in the mesh's box agree with brute force; so do `fans` fans from random
 * vertices to all others, as fans and one by one. */
static void check_queries(const fbf__bvh *b, const fbf_mesh *m, uint64_t seed, int count,
                          int fans)
{
    fbf__bvh_fan fan;
    fbf__segtri *prep = prepare_all(m);
    int *targets = malloc((size_t)m->vertex_count * sizeof(int)), n, bad = 0, hits = 0, k;
    unsigned char *hit = malloc((size_t)m->vertex_count);
    ck_assert(targets && hit);
    for (n = 0; n < count; n++) {
        double p[3], q[3];
        int expected;
        point_in_box(m, &seed, p);
        point_in_box(m, &seed, q);
        expected = brute_hits(m, prep, p, q, -1, -1);
        hits += expected;
        bad += fbf__bvh_segment_hits(b, p, q, -1, -1) != expected;
    }
    ck_assert_int_eq(fbf__bvh_fan_init(&fan, b, m->vertex_count, NULL), FBF_OK);
    for (n = 0; n < fans; n++) {
        int i = (int)(next_u64(&seed) % (uint64_t)m->vertex_count), cnt = 0;
        for (k = 0; k < m->vertex_count; k++)
            if (k != i) targets[cnt++] = k;
        ck_assert_int_eq(fbf__bvh_fan_hits(b, &fan, m->positions, i, cnt, targets, hit), FBF_OK);
        for (k = 0; k < cnt; k++) {
            int j = targets[k], expected = brute_hits(m, prep, vert(m, i), vert(m, j), i, j);
            bad += hit[k] != expected;
            bad += fbf__bvh_segment_hits(b, vert(m, i), vert(m, j), i, j) != expected;
        }
    }
    ck_assert_int_eq(bad, 0);
    ck_assert_int_gt(hits, count / 10);
    fbf__bvh_fan_free(&fan);
    free(prep);
    free(targets);
    free(hit);
}

START_TEST(test_bvh_matches_brute_force)
{
    fbf_mesh m = torus(0.7, 0.25, 24, 12);
    fbf__bvh b;
    ck_assert_int_eq(fbf__bvh_build(&b, m.vertex_count, m.positions, m.triangle_count,
                                    m.triangles, NULL),
                     FBF_OK);
    check_tree(&b, &m);
    check_queries(&b, &m, 7, UNDER_ASAN ? 2000 : 20000, 8);
    fbf__bvh_free(&b);
    fbf_mesh_free(&m);
    m = load_mesh("liver2.obj");
    ck_assert_int_eq(fbf__bvh_build(&b, m.vertex_count, m.positions, m.triangle_count,
                                    m.triangles, NULL),
                     FBF_OK);
    check_tree(&b, &m);
    check_queries(&b, &m, 8, UNDER_ASAN ? 500 : 5000, UNDER_ASAN ? 2 : 8);
    fbf__bvh_free(&b);
    ck_assert_ptr_null(b.nodes);
    fbf_mesh_free(&m);
}
END_TEST

/* Refit after a deformation answers like a fresh build (and like brute force). */
START_TEST(test_bvh_refit)
{
    fbf_mesh m = torus(0.7, 0.25, 20, 10);
    fbf__bvh b;
    int v, depth;
    ck_assert_int_eq(fbf__bvh_build(&b, m.vertex_count, m.positions, m.triangle_count,
                                    m.triangles, NULL),
                     FBF_OK);
    depth = b.depth;
    for (v = 0; v < m.vertex_count; v++) { /* a twist about x and a stretch */
        double *x = m.positions + 3 * v, y = x[1], z = x[2], a = 0.8 * x[0];
        x[0] *= 1.3;
        x[1] = y * cos(a) - z * sin(a);
        x[2] = y * sin(a) + z * cos(a);
    }
    ck_assert_int_eq(fbf__bvh_refit(&b, m.positions), FBF_OK);
    ck_assert_int_eq(b.depth, depth);
    check_tree(&b, &m);
    check_queries(&b, &m, 9, UNDER_ASAN ? 2000 : 20000, 8);
    m.positions[5] = NAN;
    ck_assert_int_eq(fbf__bvh_refit(&b, m.positions), FBF_E_NOT_FINITE);
    ck_assert_int_eq(fbf__bvh_refit(NULL, m.positions), FBF_E_INVALID_ARGUMENT);
    fbf__bvh_free(&b);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_bvh_edge_cases)
{
    static const double xyz[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    double p[3] = {0.2, 0.2, 1}, q[3] = {0.2, 0.2, -1}, bad_xyz[9];
    int *tri = malloc(3 * 1000 * sizeof(int)), t, bad_tri[3] = {0, 1, 3};
    fbf__bvh b;
    ck_assert_ptr_nonnull(tri);
    for (t = 0; t < 3000; t++) tri[t] = t % 3;
    /* No triangles: nothing is hit. */
    ck_assert_int_eq(fbf__bvh_build(&b, 3, xyz, 0, NULL, NULL), FBF_OK);
    ck_assert_int_eq(b.node_count, 0);
    ck_assert_int_eq(fbf__bvh_segment_hits(&b, p, q, -1, -1), 0);
    ck_assert_int_eq(fbf__bvh_refit(&b, xyz), FBF_OK);
    fbf__bvh_free(&b);
    /* 1000 copies of one triangle: every centroid equal, median splits, still balanced. */
    ck_assert_int_eq(fbf__bvh_build(&b, 3, xyz, 1000, tri, NULL), FBF_OK);
    ck_assert_int_le(b.depth, 10);
    ck_assert_int_eq(fbf__bvh_segment_hits(&b, p, q, -1, -1), 1);
    ck_assert_int_eq(fbf__bvh_segment_hits(&b, p, q, 0, -1), 0); /* all touch vertex 0 */
    fbf__bvh_free(&b);
    fbf__bvh_free(&b); /* twice is harmless */
    fbf__bvh_free(NULL);
    /* Bad input leaves the struct zeroed. */
    ck_assert_int_eq(fbf__bvh_build(&b, 3, xyz, 1, bad_tri, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(b.nodes);
    ck_assert_int_eq(fbf__bvh_build(&b, 3, xyz, -1, tri, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__bvh_build(&b, 3, NULL, 1, tri, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__bvh_build(NULL, 3, xyz, 1, tri, NULL), FBF_E_INVALID_ARGUMENT);
    memcpy(bad_xyz, xyz, sizeof bad_xyz);
    bad_xyz[4] = INFINITY;
    ck_assert_int_eq(fbf__bvh_build(&b, 3, bad_xyz, 1, tri, NULL), FBF_E_NOT_FINITE);
    ck_assert_ptr_null(b.nodes);
    free(tri);
}
END_TEST

/* Segments passing just beside a vertex that is extreme in the mesh's box: within tol they touch
 * (segtri.h), so the BVH's boxes must reach past the vertices; beyond 3 tol they miss. */
START_TEST(test_bvh_touching_outside_the_box)
{
    fbf_mesh m;
    fbf__bvh b;
    fbf__segtri *prep;
    int v, k, bad = 0, touching = 0;
    ck_assert_int_eq(fbf_mesh_octahedron(1, NULL, &m), FBF_OK);
    ck_assert_int_eq(fbf__bvh_build(&b, m.vertex_count, m.positions, m.triangle_count,
                                    m.triangles, NULL),
                     FBF_OK);
    prep = prepare_all(&m);
    for (v = 0; v < m.vertex_count; v++) { /* vertex v is +-1 on axis v / 2 */
        int axis = v / 2, across = (axis + 1) % 3;
        double sign = v % 2 ? -1 : 1, tol = prep[0].tol;
        for (k = 0; k < 2; k++) {
            double p[3] = {0, 0, 0}, q[3] = {0, 0, 0}, off = k ? 3 * tol : 0.5 * tol;
            int expected;
            p[axis] = q[axis] = sign * (1 + off);
            p[across] = -1;
            q[across] = 1;
            expected = brute_hits(&m, prep, p, q, -1, -1);
            touching += expected;
            bad += expected != (k == 0);
            bad += fbf__bvh_segment_hits(&b, p, q, -1, -1) != expected;
        }
    }
    ck_assert_int_eq(bad, 0);
    ck_assert_int_eq(touching, 6);
    free(prep);
    fbf__bvh_free(&b);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_bvh_deep_mesh)
{
    fbf_mesh m;
    fbf__bvh b;
    fbf__bvh_fan fan;
    ck_assert_int_eq(fbf_mesh_icosphere(5, 1, NULL, &m), FBF_OK); /* 20480 triangles */
    ck_assert_int_eq(fbf__bvh_build(&b, m.vertex_count, m.positions, m.triangle_count,
                                    m.triangles, NULL),
                     FBF_OK);
    check_tree(&b, &m);
    ck_assert_int_le(b.depth, 20);
    check_queries(&b, &m, 10, UNDER_ASAN ? 20 : 200, 0);
    ck_assert_int_eq(fbf__bvh_fan_init(&fan, &b, 10, NULL), FBF_OK);
    {
        int targets[11] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10000, 11}, k, bad = 0;
        unsigned char hit[11];
        ck_assert_int_eq(fbf__bvh_fan_hits(&b, &fan, m.positions, 0, 11, targets, hit),
                         FBF_E_INVALID_ARGUMENT); /* more than the capacity */
        ck_assert_int_eq(fbf__bvh_fan_hits(&b, &fan, m.positions, -1, 10, targets, hit),
                         FBF_E_INVALID_ARGUMENT);
        ck_assert_int_eq(fbf__bvh_fan_hits(&b, &fan, NULL, 0, 10, targets, hit),
                         FBF_E_INVALID_ARGUMENT);
        targets[3] = m.vertex_count;
        ck_assert_int_eq(fbf__bvh_fan_hits(&b, &fan, m.positions, 0, 10, targets, hit),
                         FBF_E_INVALID_ARGUMENT);
        targets[3] = 4;
        ck_assert_int_eq(fbf__bvh_fan_hits(&b, &fan, m.positions, 0, 10, targets, hit), FBF_OK);
        for (k = 0; k < 10; k++)
            bad += hit[k] != fbf__bvh_segment_hits(&b, vert(&m, 0), vert(&m, targets[k]), 0,
                                                   targets[k]);
        ck_assert_int_eq(bad, 0);
        ck_assert_int_eq(fbf__bvh_fan_hits(&b, &fan, m.positions, 0, 0, NULL, NULL), FBF_OK);
    }
    fbf__bvh_fan_free(&fan);
    fbf__bvh_free(&b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---- culling: convex meshes keep everything -------------------------------------------------- */

/* The bitset is symmetric, has no diagonal and holds 2 kept_count bits. */
static void check_bitset(const unsigned char *kept, int n, long count)
{
    long bits = 0, bad = 0;
    int u, v;
    for (u = 0; u < n; u++) {
        bad += fbf__cull_is_kept(kept, n, u, u);
        for (v = 0; v < n; v++) {
            int k = fbf__cull_is_kept(kept, n, u, v);
            bits += k;
            bad += k != fbf__cull_is_kept(kept, n, v, u);
        }
    }
    ck_assert_int_eq(bad, 0);
    ck_assert_int_eq(bits, 2 * count);
}

static void check_keeps_all(const fbf_mesh *m, int with_brute_force)
{
    long count = -1;
    unsigned char *kept = cull(m, 0, &count);
    ck_assert_int_eq(count, all_pairs(m));
    check_bitset(kept, m->vertex_count, count);
    free(kept);
    if (!with_brute_force) return;
    kept = cull(m, 1, &count);
    ck_assert_int_eq(count, all_pairs(m));
    free(kept);
}

START_TEST(test_cull_icospheres)
{
    fbf_mesh m;
    ck_assert_int_eq(fbf_mesh_icosphere(_i, 1, NULL, &m), FBF_OK);
    check_keeps_all(&m, _i < 3 || !UNDER_ASAN);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_cull_octahedron_and_ball)
{
    fbf_mesh m;
    ck_assert_int_eq(fbf_mesh_octahedron(2, NULL, &m), FBF_OK);
    check_keeps_all(&m, 1);
    fbf_mesh_free(&m);
    ck_assert_int_eq(fbf_mesh_icosahedron(2, NULL, &m), FBF_OK);
    check_keeps_all(&m, 1);
    fbf_mesh_free(&m);
    /* ball.obj is written with 6 decimals: about half its quads fold inward by up to 4e-6 rad,
     * which FBF__CULL_OUTWARD_EPS = 1e-5 tolerates (see cull.h). */
    m = load_mesh("ball.obj");
    check_keeps_all(&m, 1);
    fbf_mesh_free(&m);
}
END_TEST

/* ---- culling: the torus ---------------------------------------------------------------------- */

/* Solid angle of triangle abc seen from x (Van Oosterom and Strackee), over 4 pi. */
static double solid_angle(const double *a, const double *b, const double *c, const double *x)
{
    double u[3], v[3], w[3], lu, lv, lw, det, den;
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = a[k] - x[k];
        v[k] = b[k] - x[k];
        w[k] = c[k] - x[k];
    }
    lu = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    lv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    lw = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
          u[2] * (v[0] * w[1] - v[1] * w[0]);
    den = lu * lv * lw + (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) * lw +
          (v[0] * w[0] + v[1] * w[1] + v[2] * w[2]) * lu +
          (w[0] * u[0] + w[1] * u[1] + w[2] * u[2]) * lv;
    return 2 * atan2(det, den) / (4 * PI);
}

/* Winding number of the mesh about x: 1 inside, 0 outside, 1/2 on a face. */
static double winding(const fbf_mesh *m, const double *x)
{
    double w = 0;
    int t;
    for (t = 0; t < m->triangle_count; t++) {
        const int *v = m->triangles + 3 * t;
        w += solid_angle(vert(m, v[0]), vert(m, v[1]), vert(m, v[2]), x);
    }
    return w;
}

/* Distance from x to the closest point of triangle abc (Ericson, Real-Time Collision Detection
 * 5.1.5), squared. */
static double dist2_to_triangle(const double *a, const double *b, const double *c,
                                const double *x)
{
    double ab[3], ac[3], ax[3], y[3], d1, d2, d3, d4, d5, d6, va, vb, vc, s, t, den;
    int k;
    for (k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k];
        ac[k] = c[k] - a[k];
        ax[k] = x[k] - a[k];
    }
    d1 = ab[0] * ax[0] + ab[1] * ax[1] + ab[2] * ax[2];
    d2 = ac[0] * ax[0] + ac[1] * ax[1] + ac[2] * ax[2];
    d3 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    d4 = ab[0] * ac[0] + ab[1] * ac[1] + ab[2] * ac[2];
    d5 = d4;
    d6 = ac[0] * ac[0] + ac[1] * ac[1] + ac[2] * ac[2];
    /* barycentric of the projection, clamped to the triangle */
    va = d3 * d6 - d4 * d5;
    vb = d6 * d1 - d4 * d2;
    vc = d3 * d2 - d5 * d1;
    den = va;
    s = vb / den;
    t = vc / den;
    if (s < 0 || t < 0 || s + t > 1) { /* outside: the closest point is on an edge */
        double best = INFINITY;
        const double *e[3][2];
        int i;
        e[0][0] = a; e[0][1] = b;
        e[1][0] = b; e[1][1] = c;
        e[2][0] = c; e[2][1] = a;
        for (i = 0; i < 3; i++) {
            double d[3], f[3], dd = 0, df = 0, h, r = 0;
            for (k = 0; k < 3; k++) {
                d[k] = e[i][1][k] - e[i][0][k];
                f[k] = x[k] - e[i][0][k];
                dd += d[k] * d[k];
                df += d[k] * f[k];
            }
            h = df / dd < 0 ? 0 : df / dd > 1 ? 1 : df / dd;
            for (k = 0; k < 3; k++) r += (f[k] - h * d[k]) * (f[k] - h * d[k]);
            if (r < best) best = r;
        }
        return best;
    }
    for (k = 0; k < 3; k++) y[k] = ax[k] - s * ab[k] - t * ac[k];
    return y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
}

static double dist_to_mesh(const fbf_mesh *m, const double *x)
{
    double best = INFINITY;
    int t;
    for (t = 0; t < m->triangle_count; t++) {
        const int *v = m->triangles + 3 * t;
        double d = dist2_to_triangle(vert(m, v[0]), vert(m, v[1]), vert(m, v[2]), x);
        if (d < best) best = d;
    }
    return sqrt(best);
}

/* Points at t = 1/4, 1/2, 3/4 of every kept fiber are inside the torus (winding number 1) or, for
 * fibers along its surface (across a planar quad), on it. Returns the number that are not. */
static long kept_fibers_outside(const fbf_mesh *m, const unsigned char *kept, long *on_surface)
{
    long outside = 0;
    int u, v, s, k;
    *on_surface = 0;
    for (u = 0; u < m->vertex_count; u++)
        for (v = u + 1; v < m->vertex_count; v++) {
            if (!fbf__cull_is_kept(kept, m->vertex_count, u, v)) continue;
            for (s = 1; s <= 3; s++) {
                double x[3], w;
                for (k = 0; k < 3; k++)
                    x[k] = vert(m, u)[k] + 0.25 * s * (vert(m, v)[k] - vert(m, u)[k]);
                w = winding(m, x);
                if (fabs(w - 1) < 1e-6) continue;
                if (dist_to_mesh(m, x) < 1e-12) (*on_surface)++;
                else outside++;
            }
        }
    return outside;
}

START_TEST(test_cull_torus)
{
    const int segments = 24, rings = 12;
    fbf_mesh m = torus(1, 0.3, segments, rings);
    long count, outside, on_surface, ring_dropped = 0, hole_kept = 0;
    unsigned char *kept = cull(&m, 0, &count);
    int s, k, l;
    check_bitset(kept, m.vertex_count, count);
    ck_assert_int_lt(count, all_pairs(&m));
    ck_assert_int_gt(count, all_pairs(&m) / 5);
    /* Two vertices of one cross-section ring: a chord of a convex polygon in the solid. */
    for (s = 0; s < segments; s++)
        for (k = 0; k < rings; k++)
            for (l = k + 1; l < rings; l++)
                ring_dropped += !fbf__cull_is_kept(kept, m.vertex_count, s * rings + k,
                                                   s * rings + l);
    ck_assert_int_eq(ring_dropped, 0);
    /* Opposite sides of the main circle: every such fiber crosses the axis, in the hole. */
    for (s = 0; s < segments / 2; s++)
        for (k = 0; k < rings; k++)
            for (l = 0; l < rings; l++)
                hole_kept += fbf__cull_is_kept(kept, m.vertex_count, s * rings + k,
                                               (s + segments / 2) * rings + l);
    ck_assert_int_eq(hole_kept, 0);
    outside = kept_fibers_outside(&m, kept, &on_surface);
    ck_assert_msg(outside == 0, "%ld points of kept fibers are outside the torus", outside);
    free(kept);
    fbf_mesh_free(&m);
}
END_TEST

/* ---- culling: BVH and brute force keep the same fibers --------------------------------------- */

static void check_same_as_brute_force(const fbf_mesh *m)
{
    long count_bvh = -1, count_brute = -2;
    unsigned char *bvh = cull(m, 0, &count_bvh), *brute = cull(m, 1, &count_brute);
    ck_assert_int_eq(count_bvh, count_brute);
    ck_assert(memcmp(bvh, brute, fbf__cull_bitset_bytes(m->vertex_count)) == 0);
    ck_assert_int_lt(count_bvh, all_pairs(m));
    free(bvh);
    free(brute);
}

START_TEST(test_cull_same_torus)
{
    fbf_mesh m = torus(1, 0.3, 24, 12);
    check_same_as_brute_force(&m);
    fbf_mesh_free(&m);
    m = torus(1, 0.6, 9, 5); /* a fat, coarse one */
    check_same_as_brute_force(&m);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_cull_same_liver2)
{
    fbf_mesh m = load_mesh("liver2.obj");
    check_same_as_brute_force(&m);
    fbf_mesh_free(&m);
}
END_TEST

static int long_tests(void)
{
    const char *e = getenv("FBF_LONG_TESTS");
    return e && strcmp(e, "1") == 0;
}

START_TEST(test_cull_same_long)
{
    static const char *const names[] = {"malleus.obj", "spot.obj"};
    fbf_mesh m;
    if (!long_tests()) return; /* FBF_LONG_TESTS=1: about 20 s and 110 s at -O2 */
    m = load_mesh(names[_i]);
    check_same_as_brute_force(&m);
    fbf_mesh_free(&m);
}
END_TEST

/* ---- culling: arguments and allocation failures ---------------------------------------------- */

static int all_zero(const unsigned char *x, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (x[i]) return 0;
    return 1;
}

START_TEST(test_cull_arguments)
{
    fbf_mesh m = torus(1, 0.3, 6, 4);
    size_t bytes = fbf__cull_bitset_bytes(m.vertex_count);
    unsigned char *kept = malloc(bytes);
    long count;
    int n = m.vertex_count, t = m.triangle_count, saved;
    ck_assert_ptr_nonnull(kept);
    ck_assert_uint_eq(fbf__cull_bitset_bytes(24), 72);
    ck_assert_uint_eq(fbf__cull_bitset_bytes(3), 2);
    memset(kept, 0xFF, bytes);
    count = 5;
    ck_assert_int_eq(fbf__cull_fibers(n, NULL, t, m.triangles, NULL, 0, kept, &count),
                     FBF_E_INVALID_ARGUMENT);
    ck_assert(all_zero(kept, bytes) && count == 0);
    ck_assert_int_eq(fbf__cull_fibers(n, m.positions, t, NULL, NULL, 0, kept, &count),
                     FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cull_fibers(0, m.positions, t, m.triangles, NULL, 0, kept, &count),
                     FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cull_fibers(n, m.positions, -1, m.triangles, NULL, 0, kept, &count),
                     FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cull_fibers(n, m.positions, t, m.triangles, NULL, 0, NULL, &count),
                     FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf__cull_fibers(n, m.positions, t, m.triangles, NULL, 0, kept, NULL),
                     FBF_E_INVALID_ARGUMENT);
    saved = m.triangles[7];
    m.triangles[7] = n;
    memset(kept, 0xFF, bytes);
    ck_assert_int_eq(fbf__cull_fibers(n, m.positions, t, m.triangles, NULL, 1, kept, &count),
                     FBF_E_INVALID_ARGUMENT);
    ck_assert(all_zero(kept, bytes));
    m.triangles[7] = saved;
    m.positions[4] = NAN;
    ck_assert_int_eq(fbf__cull_fibers(n, m.positions, t, m.triangles, NULL, 0, kept, &count),
                     FBF_E_NOT_FINITE);
    /* No triangles: nothing to leave through, every pair kept. */
    ck_assert_int_eq(fbf__cull_fibers(3, m.positions + 6, 0, NULL, NULL, 0, kept, &count), FBF_OK);
    ck_assert_int_eq(count, 3);
    free(kept);
    fbf_mesh_free(&m);
}
END_TEST

/* fbf__cull_fibers on ctx's mesh: on a failure no pair kept and count 0. */
typedef struct cull_case {
    fbf_mesh m;
    int brute;
    unsigned char *kept;
    size_t bytes;
} cull_case;

static fbf_status cull_alloc_case(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    const cull_case *c = ctx;
    long count = -1;
    fbf_status st;
    memset(c->kept, 0xFF, c->bytes);
    st = fbf__cull_fibers(c->m.vertex_count, c->m.positions, c->m.triangle_count, c->m.triangles,
                          a, c->brute, c->kept, &count);
    if (st != FBF_OK)
        ck_assert_msg(count == 0 && all_zero(c->kept, c->bytes),
                      "allocation %ld failing: count %ld, or pairs kept", state->fail_at, count);
    return st;
}

START_TEST(test_cull_allocation_failures)
{
    cull_case c;
    c.m = torus(1, 0.3, 12, 6);
    c.bytes = fbf__cull_bitset_bytes(c.m.vertex_count);
    c.kept = malloc(c.bytes);
    ck_assert_ptr_nonnull(c.kept);
    for (c.brute = 0; c.brute <= 1; c.brute++)
        ck_assert_int_ge(for_each_failing_allocation(cull_alloc_case, &c, 100), c.brute ? 6 : 11);
    free(c.kept);
    fbf_mesh_free(&c.m);
}
END_TEST

/* fbf__bvh_build on the mesh ctx: b.nodes NULL after a failure. */
static fbf_status bvh_build_case(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    const fbf_mesh *m = ctx;
    fbf__bvh b;
    fbf_status st;
    (void)state;
    memset(&b, 0xA5, sizeof b);
    st = fbf__bvh_build(&b, m->vertex_count, m->positions, m->triangle_count, m->triangles, a);
    if (st == FBF_OK) fbf__bvh_free(&b);
    else ck_assert_ptr_null(b.nodes);
    return st;
}

/* fbf__bvh_fan_init of capacity 10 on the bvh ctx. */
static fbf_status bvh_fan_case(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    fbf__bvh_fan fan;
    const fbf_status st = fbf__bvh_fan_init(&fan, ctx, 10, a);
    (void)state;
    if (st == FBF_OK) fbf__bvh_fan_free(&fan);
    return st;
}

START_TEST(test_bvh_allocation_failures)
{
    fbf_mesh m = torus(1, 0.3, 12, 6);
    fbf__bvh b;
    ck_assert_int_gt(for_each_failing_allocation(bvh_build_case, &m, 100), 0);
    ck_assert_int_eq(fbf__bvh_build(&b, m.vertex_count, m.positions, m.triangle_count,
                                    m.triangles, NULL),
                     FBF_OK);
    ck_assert_int_eq(for_each_failing_allocation(bvh_fan_case, &b, 2), 2);
    fbf__bvh_free(&b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---- the torus generator --------------------------------------------------------------------- */

static double signed_volume(const fbf_mesh *m)
{
    double v = 0;
    int t;
    for (t = 0; t < m->triangle_count; t++) {
        const double *a = vert(m, m->triangles[3 * t]), *b = vert(m, m->triangles[3 * t + 1]);
        const double *c = vert(m, m->triangles[3 * t + 2]);
        v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
             a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    return v / 6;
}

/* Every directed edge once and its reverse once: closed and consistently oriented. */
static void check_closed_oriented(const fbf_mesh *m)
{
    size_t n = (size_t)m->vertex_count;
    unsigned char *uses = calloc(n * n, 1);
    long bad = 0, edges = 0;
    int i;
    ck_assert_ptr_nonnull(uses);
    for (i = 0; i < 3 * m->triangle_count; i++) {
        int a = m->triangles[i], b = m->triangles[i % 3 == 2 ? i - 2 : i + 1];
        bad += a == b || uses[(size_t)a * n + b]++ != 0;
    }
    for (i = 0; i < 3 * m->triangle_count; i++) {
        int a = m->triangles[i], b = m->triangles[i % 3 == 2 ? i - 2 : i + 1];
        bad += uses[(size_t)b * n + a] != 1;
        edges += a < b;
    }
    ck_assert_int_eq(bad, 0);
    ck_assert_int_eq(m->vertex_count - edges + m->triangle_count, 0); /* genus 1 */
    free(uses);
}

START_TEST(test_torus_generator)
{
    fbf_mesh m = torus(1, 0.3, 24, 12);
    double smooth = 2 * PI * PI * 1 * 0.3 * 0.3, v = signed_volume(&m);
    int i, bad = 0;
    ck_assert_int_eq(m.vertex_count, 288);
    ck_assert_int_eq(m.triangle_count, 576);
    check_closed_oriented(&m);
    ck_assert(v > 0.9 * smooth && v < smooth);
    for (i = 0; i < m.vertex_count; i++) { /* on the smooth torus */
        const double *x = vert(&m, i);
        double r = sqrt(x[0] * x[0] + x[1] * x[1]) - 1;
        bad += fabs(sqrt(r * r + x[2] * x[2]) - 0.3) > 1e-12;
    }
    ck_assert_int_eq(bad, 0);
    ck_assert(fabs(vert(&m, 0)[0] - 1.3) < 1e-15 && vert(&m, 3)[2] > 0.3 - 1e-15);
    fbf_mesh_free(&m);
    m = torus(2, 1, 3, 3);
    check_closed_oriented(&m);
    ck_assert(signed_volume(&m) > 0);
    fbf_mesh_free(&m);
}
END_TEST

/* fbf_mesh_torus(1, 0.3, 24, 12): a failure leaves no positions, a success keeps the allocator. */
static fbf_status torus_alloc_case(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    fbf_mesh m;
    fbf_status st;
    (void)ctx;
    memset(&m, 0xA5, sizeof m);
    st = fbf_mesh_torus(1, 0.3, 24, 12, a, &m);
    if (st != FBF_OK) {
        ck_assert_ptr_null(m.positions);
        return st;
    }
    ck_assert_ptr_eq(m.allocator.user, state);
    fbf_mesh_free(&m);
    return st;
}

START_TEST(test_torus_arguments)
{
    fbf_mesh m;
    memset(&m, 0xA5, sizeof m);
    ck_assert_int_eq(fbf_mesh_torus(1, 0.3, 2, 12, NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(m.positions);
    ck_assert_int_eq(fbf_mesh_torus(1, 0.3, 24, 2, NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_torus(1, 1, 24, 12, NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_torus(1, 0, 24, 12, NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_torus(NAN, 0.3, 24, 12, NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_torus(INFINITY, 0.3, 24, 12, NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_torus(1, 0.3, 1 << 20, 1 << 20, NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_torus(1, 0.3, 24, 12, NULL, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(for_each_failing_allocation(torus_alloc_case, NULL, 2), 2);
}
END_TEST

Suite *cull_suite(void)
{
    Suite *s = suite_create("cull");
    TCase *segtri = tcase_create("segment-triangle");
    TCase *bvh = tcase_create("bvh");
    TCase *convex = tcase_create("convex");
    TCase *concave = tcase_create("concave");
    TCase *same = tcase_create("bvh equals brute force");
    TCase *misc = tcase_create("arguments and allocation");

    tcase_add_test(segtri, test_segtri_crossing);
    tcase_add_test(segtri, test_segtri_parallel_and_coplanar);
    tcase_add_test(segtri, test_segtri_touching);
    tcase_add_test(segtri, test_segtri_ends);
    tcase_add_test(segtri, test_segtri_degenerate_triangle);
    tcase_add_test(segtri, test_segtri_scale_invariance);
    tcase_add_test(segtri, test_segtri_no_cracks);
    tcase_add_test(segtri, test_segtri_random_oracle);
    tcase_set_timeout(segtri, 60);
    suite_add_tcase(s, segtri);

    tcase_add_test(bvh, test_bvh_matches_brute_force);
    tcase_add_test(bvh, test_bvh_refit);
    tcase_add_test(bvh, test_bvh_edge_cases);
    tcase_add_test(bvh, test_bvh_touching_outside_the_box);
    tcase_add_test(bvh, test_bvh_deep_mesh);
    tcase_set_timeout(bvh, 120);
    suite_add_tcase(s, bvh);

    tcase_add_loop_test(convex, test_cull_icospheres, 0, 4);
    tcase_add_test(convex, test_cull_octahedron_and_ball);
    tcase_set_timeout(convex, 120);
    suite_add_tcase(s, convex);

    tcase_add_test(concave, test_cull_torus);
    tcase_set_timeout(concave, 120);
    suite_add_tcase(s, concave);

    tcase_add_test(same, test_cull_same_torus);
    tcase_add_test(same, test_cull_same_liver2);
    tcase_add_loop_test(same, test_cull_same_long, 0, 2);
    tcase_set_timeout(same, 1200);
    suite_add_tcase(s, same);

    tcase_add_test(misc, test_cull_arguments);
    tcase_add_test(misc, test_cull_allocation_failures);
    tcase_add_test(misc, test_bvh_allocation_failures);
    tcase_add_test(misc, test_torus_generator);
    tcase_add_test(misc, test_torus_arguments);
    tcase_set_timeout(misc, 60);
    suite_add_tcase(s, misc);
    return s;
}
