/* Fiber culling for concave objects (docs/method.md, "Concave objects"); the rules are in
 * cull.h. */
#include "cull.h"

#include "bvh.h"
#include "common.h"
#include "segtri.h"
#include "vec3.h"

#include <math.h>
#include <string.h>

typedef struct cull_ctx {
    int n, nt;
    const double *xyz;
    const int *tri;
    const fbf_allocator *al;
    int *vstart;      /* n + 1 offsets into vfaces */
    int *vfaces;      /* faces touching each vertex (the paper's Shared[i][kk]), by face index */
    double *normal;   /* unit A_k / |A_k| per face; 0 for a face of zero area */
    fbf__segtri *prep; /* brute force: prepared triangles in input order */
    fbf__bvh bvh;     /* otherwise, with scratch for the fans of one vertex's fibers */
    fbf__bvh_fan fan;
    int *targets;     /* the fibers of one vertex still to test against the triangles */
    unsigned char *hit;
} cull_ctx;

size_t fbf__cull_bitset_bytes(int vertex_count)
{
    size_t n = vertex_count > 0 ? (size_t)vertex_count : 0;
    return (n * n + 7) / 8;
}

int fbf__cull_is_kept(const unsigned char *kept, int vertex_count, int u, int v)
{
    size_t bit = (size_t)u * (size_t)vertex_count + (size_t)v;
    return (kept[bit >> 3] >> (bit & 7)) & 1;
}

static void set_bit(unsigned char *kept, size_t bit)
{
    kept[bit >> 3] |= (unsigned char)(1u << (bit & 7));
}

static fbf_status check_args(int nv, const double *xyz, int nt, const int *tri,
                             const unsigned char *kept, const long *kept_count)
{
    int i;
    if (!xyz || !kept || !kept_count || nv < 1 || nv > FBF__CULL_MAX_VERTICES || nt < 0 ||
        (nt > 0 && !tri))
        return FBF_E_INVALID_ARGUMENT;
    for (i = 0; i < 3 * nt; i++)
        if (tri[i] < 0 || tri[i] >= nv) return FBF_E_INVALID_ARGUMENT;
    for (i = 0; i < 3 * nv; i++)
        if (!fbf__is_finite(xyz[i])) return FBF_E_NOT_FINITE;
    return FBF_OK;
}

/* The paper's neighborhoods (docs/method.md, "Geometry"): the faces touching each vertex, as
 * offsets vstart and list vfaces. */
static void build_incidence(cull_ctx *c)
{
    int i, f;
    for (i = 0; i < 3 * c->nt; i++) c->vstart[c->tri[i] + 1]++;
    for (i = 0; i < c->n; i++) c->vstart[i + 1] += c->vstart[i];
    for (f = 0; f < c->nt; f++) {
        for (i = 0; i < 3; i++) {
            int v = c->tri[3 * f + i];
            c->vfaces[c->vstart[v]++] = f; /* vstart[v] runs up to the start of v + 1 */
        }
    }
    for (i = c->n; i > 0; i--) c->vstart[i] = c->vstart[i - 1];
    c->vstart[0] = 0;
}

/* Unit direction of the face area vector A_k = 1/2 (s_b - s_a) x (s_c - s_a) (docs/method.md,
 * Eq. 10). */
static void face_normals(cull_ctx *c)
{
    int f;
    for (f = 0; f < c->nt; f++) {
        const int *v = c->tri + 3 * f;
        double *n = c->normal + 3 * f;
        fbf__triangle_normal(c->xyz + 3 * v[0], c->xyz + 3 * v[1], c->xyz + 3 * v[2], n);
        fbf__vec3_normalise(n); /* a face of zero area keeps n = 0 */
    }
}

static void free_ctx(cull_ctx *c)
{
    fbf__free(c->al, c->vstart);
    fbf__free(c->al, c->vfaces);
    fbf__free(c->al, c->normal);
    fbf__free(c->al, c->prep);
    fbf__free(c->al, c->targets);
    fbf__free(c->al, c->hit);
    fbf__bvh_fan_free(&c->fan);
    fbf__bvh_free(&c->bvh);
}

static fbf_status setup_ctx(cull_ctx *c, int brute_force)
{
    int t;
    c->vstart = fbf__calloc(c->al, (size_t)c->n + 1, sizeof(int));
    c->vfaces = fbf__calloc(c->al, 3 * (size_t)c->nt, sizeof(int));
    c->normal = fbf__calloc(c->al, 3 * (size_t)c->nt, sizeof(double));
    c->targets = fbf__calloc(c->al, (size_t)c->n, sizeof(int));
    c->hit = fbf__calloc(c->al, (size_t)c->n, 1);
    if (brute_force) c->prep = fbf__calloc(c->al, (size_t)c->nt, sizeof(fbf__segtri));
    if (!c->vstart || !c->vfaces || !c->normal || !c->targets || !c->hit ||
        (brute_force && !c->prep))
        return FBF_E_NOMEM;
    if (!brute_force) {
        fbf_status st = fbf__bvh_build(&c->bvh, c->n, c->xyz, c->nt, c->tri, c->al);
        if (st == FBF_OK) st = fbf__bvh_fan_init(&c->fan, &c->bvh, c->n, c->al);
        if (st != FBF_OK) return st;
    }
    for (t = 0; brute_force && t < c->nt; t++) {
        const int *v = c->tri + 3 * t;
        fbf__segtri_prepare(c->xyz + 3 * v[0], c->xyz + 3 * v[1], c->xyz + 3 * v[2], &c->prep[t]);
    }
    build_incidence(c);
    face_normals(c);
    return FBF_OK;
}

static int face_has(const int *v, int x) { return v[0] == x || v[1] == x || v[2] == x; }

/* i and j are corners of one face (the mesh edges included). */
static int share_face(const cull_ctx *c, int i, int j)
{
    int k;
    for (k = c->vstart[i]; k < c->vstart[i + 1]; k++)
        if (face_has(c->tri + 3 * c->vfaces[k], j)) return 1;
    return 0;
}

/* Rule (1) at i (docs/method.md, "Concave objects"): some face k touching i has
 * A_k . (s_j - s_i) > eps |A_k| |s_j - s_i| (eps: cull.h). */
static int leaves_outward(const cull_ctx *c, int i, int j)
{
    const double *si = c->xyz + 3 * i, *sj = c->xyz + 3 * j;
    double d[3], bound;
    int k;
    fbf__vec3_sub(sj, si, d);
    bound = FBF__CULL_OUTWARD_EPS * FBF__CULL_OUTWARD_EPS * fbf__vec3_dot(d, d);
    for (k = c->vstart[i]; k < c->vstart[i + 1]; k++) {
        double x = fbf__vec3_dot(c->normal + 3 * c->vfaces[k], d);
        if (x > 0 && x * x > bound) return 1;
    }
    return 0;
}

/* Rule (2) by brute force (docs/method.md, "Concave objects"): s_i s_j hits a triangle touching
 * neither i nor j. */
static int crosses_brute(const cull_ctx *c, int i, int j)
{
    const double *p = c->xyz + 3 * i, *q = c->xyz + 3 * j;
    int t;
    for (t = 0; t < c->nt; t++) {
        const int *v = c->tri + 3 * t;
        if (face_has(v, i) || face_has(v, j)) continue;
        if (fbf__segtri_hits(&c->prep[t], p, q)) return 1;
    }
    return 0;
}

static long keep(unsigned char *kept, size_t n, int i, int j)
{
    set_bit(kept, (size_t)i * n + (size_t)j);
    set_bit(kept, (size_t)j * n + (size_t)i);
    return 1;
}

/* The fibers i-j, j > i: face-sharing ones kept, rule (1) first, then rule (2) for the rest,
 * all of them in one BVH fan (or one by one by brute force). Returns how many were kept. */
static long cull_vertex(cull_ctx *c, int i, unsigned char *kept)
{
    size_t n = (size_t)c->n;
    long count = 0;
    int j, k, m = 0;
    for (j = i + 1; j < c->n; j++) {
        if (share_face(c, i, j)) count += keep(kept, n, i, j);
        else if (!leaves_outward(c, i, j) && !leaves_outward(c, j, i)) c->targets[m++] = j;
    }
    if (c->prep) {
        for (k = 0; k < m; k++) c->hit[k] = (unsigned char)crosses_brute(c, i, c->targets[k]);
    } else {
        fbf__bvh_fan_hits(&c->bvh, &c->fan, c->xyz, i, m, c->targets, c->hit); /* cannot fail */
    }
    for (k = 0; k < m; k++)
        if (!c->hit[k]) count += keep(kept, n, i, c->targets[k]);
    return count;
}

static long cull_pairs(cull_ctx *c, unsigned char *kept)
{
    long count = 0;
    int i;
    for (i = 0; i < c->n; i++) count += cull_vertex(c, i, kept);
    return count;
}

fbf_status fbf__cull_fibers(int vertex_count, const double *xyz, int triangle_count,
                            const int *tri, const fbf_allocator *a, int brute_force,
                            unsigned char *kept, long *kept_count)
{
    fbf_status st = check_args(vertex_count, xyz, triangle_count, tri, kept, kept_count);
    fbf_allocator al = fbf__allocator_or_default(a);
    cull_ctx c;
    if (kept_count) *kept_count = 0;
    if (kept && vertex_count >= 1 && vertex_count <= FBF__CULL_MAX_VERTICES)
        memset(kept, 0, fbf__cull_bitset_bytes(vertex_count));
    if (st != FBF_OK) return st;
    memset(&c, 0, sizeof c);
    c.n = vertex_count;
    c.nt = triangle_count;
    c.xyz = xyz;
    c.tri = tri;
    c.al = &al;
    st = setup_ctx(&c, brute_force);
    if (st == FBF_OK) *kept_count = cull_pairs(&c, kept);
    free_ctx(&c);
    return st;
}
