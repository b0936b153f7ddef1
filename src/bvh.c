/* Bounding-volume hierarchy for the segment queries of fiber culling (see bvh.h). */
#include "bvh.h"

#include "common.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* ---- build ----------------------------------------------------------------------------------- */

/* A range of slots still to be turned into the subtree of node `node`. */
typedef struct build_task { int node, first, count, depth; } build_task;

static double centroid_key(const double *cent, int t, int axis) { return cent[3 * t + axis]; }

/* Reorders idx[0..n-1] so that idx[nth] has the key it would have sorted and no key before it is
 * larger, none after it smaller (Hoare selection, middle pivot; deterministic). */
static void select_nth(int *idx, int n, int nth, const double *cent, int axis)
{
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        double pivot = centroid_key(cent, idx[lo + (hi - lo) / 2], axis);
        int i = lo, j = hi;
        while (i <= j) {
            while (centroid_key(cent, idx[i], axis) < pivot) i++;
            while (centroid_key(cent, idx[j], axis) > pivot) j--;
            if (i <= j) {
                int s = idx[i];
                idx[i++] = idx[j];
                idx[j--] = s;
            }
        }
        if (nth <= j) hi = j;
        else if (nth >= i) lo = i;
        else return;
    }
}

/* The bounding box lo, hi of the centroids of idx[0..n-1], n >= 1. */
static void centroid_bounds(const double *cent, const int *idx, int n, double *lo, double *hi)
{
    int k, s;
    for (k = 0; k < 3; k++) lo[k] = hi[k] = cent[3 * idx[0] + k];
    for (s = 1; s < n; s++) {
        for (k = 0; k < 3; k++) {
            double x = cent[3 * idx[s] + k];
            if (x < lo[k]) lo[k] = x;
            if (x > hi[k]) hi[k] = x;
        }
    }
}

/* The axis along which the box lo, hi is longest. */
static int longest_axis(const double *lo, const double *hi)
{
    int k, best = 0;
    for (k = 1; k < 3; k++)
        if (hi[k] - lo[k] > hi[best] - lo[best]) best = k;
    return best;
}

/* ---- binned SAH split ---- */

#define SAH_BINS 16
#define SAH_MAX_DEPTH 32 /* from there on median splits: depth <= 32 + 29 (2^31 / 2^29 = 4) */

typedef struct sah_bin { double box[6]; int count; } sah_bin;

static void box_empty(double *box)
{
    int k;
    for (k = 0; k < 3; k++) {
        box[k] = DBL_MAX;
        box[k + 3] = -DBL_MAX;
    }
}

/* box (lower corner, then upper) grown to hold the box lo, hi. */
static void box_grow(double *box, const double *lo, const double *hi)
{
    int k;
    for (k = 0; k < 3; k++) {
        if (lo[k] < box[k]) box[k] = lo[k];
        if (hi[k] > box[k + 3]) box[k + 3] = hi[k];
    }
}

static double box_area(const double *box)
{
    double x = box[3] - box[0], y = box[4] - box[1], z = box[5] - box[2];
    return x < 0 ? 0 : x * y + y * z + z * x;
}

typedef struct split_ctx {
    const double *cent;  /* 3 per triangle */
    const double *tbox;  /* 6 per triangle: its vertex box */
} split_ctx;

static int bin_of(double x, double lo, double scale)
{
    int b = (int)((x - lo) * scale);
    return b < 0 ? 0 : b >= SAH_BINS ? SAH_BINS - 1 : b;
}

/* Best SAH cost of splitting idx[0..n-1] between bins along axis; *split_bin gets the first bin
 * of the right side. DBL_MAX when no split leaves both sides non-empty. */
static double sah_axis(const split_ctx *sc, const int *idx, int n, int axis, double lo,
                       double scale, int *split_bin)
{
    sah_bin bins[SAH_BINS];
    double right_area[SAH_BINS], acc[6], best = DBL_MAX;
    int right_count[SAH_BINS], b, s, count = 0;
    for (b = 0; b < SAH_BINS; b++) {
        box_empty(bins[b].box);
        bins[b].count = 0;
    }
    for (s = 0; s < n; s++) {
        const double *tb = sc->tbox + 6 * idx[s];
        sah_bin *bin = &bins[bin_of(sc->cent[3 * idx[s] + axis], lo, scale)];
        box_grow(bin->box, tb, tb + 3);
        bin->count++;
    }
    box_empty(acc);
    for (b = SAH_BINS - 1; b > 0; b--) {
        box_grow(acc, bins[b].box, bins[b].box + 3);
        count += bins[b].count;
        right_area[b] = box_area(acc);
        right_count[b] = count;
    }
    box_empty(acc);
    count = 0;
    for (b = 1; b < SAH_BINS; b++) {
        double cost;
        box_grow(acc, bins[b - 1].box, bins[b - 1].box + 3);
        count += bins[b - 1].count;
        if (count == 0 || right_count[b] == 0) continue;
        cost = box_area(acc) * count + right_area[b] * right_count[b];
        if (cost < best) {
            best = cost;
            *split_bin = b;
        }
    }
    return best;
}

/* Moves the triangles of idx[0..n-1] whose centroid falls below bin split_bin first; returns
 * their number. */
static int partition_bins(const split_ctx *sc, int *idx, int n, int axis, double lo,
                          double scale, int split_bin)
{
    int i = 0, j = n - 1;
    while (i <= j) {
        if (bin_of(sc->cent[3 * idx[i] + axis], lo, scale) < split_bin) {
            i++;
        } else {
            int t = idx[i];
            idx[i] = idx[j];
            idx[j--] = t;
        }
    }
    return i;
}

/* Orders idx[0..n-1] for a split and returns the left side's size (1..n-1): the binned SAH split
 * over the three axes, or the median along the longest centroid axis when SAH finds none or the
 * tree is already SAH_MAX_DEPTH deep. */
static int choose_split(const split_ctx *sc, int *idx, int n, int depth)
{
    double lo[3], hi[3], scale[3], best = DBL_MAX;
    int k, s, axis = -1, bin = 0;
    centroid_bounds(sc->cent, idx, n, lo, hi);
    for (k = 0; k < 3 && depth < SAH_MAX_DEPTH; k++) {
        double cost;
        int b = 0;
        if (!(hi[k] > lo[k])) continue;
        scale[k] = SAH_BINS / (hi[k] - lo[k]);
        if (!fbf__is_finite(scale[k])) continue; /* a spread too small to bin */
        cost = sah_axis(sc, idx, n, k, lo[k], scale[k], &b);
        if (cost < best) {
            best = cost;
            axis = k;
            bin = b;
        }
    }
    if (axis >= 0) {
        s = partition_bins(sc, idx, n, axis, lo[axis], scale[axis], bin);
        if (s > 0 && s < n) return s;
    }
    select_nth(idx, n, n / 2, sc->cent, longest_axis(lo, hi));
    return n / 2;
}

/* Splits the tree's slots into nodes (structure only; boxes come from the refit). Iterative:
 * the pending tasks never exceed depth + 1 <= FBF__BVH_MAX_DEPTH + 2. */
static void build_structure(fbf__bvh *b, const split_ctx *sc)
{
    build_task stack[FBF__BVH_MAX_DEPTH + 2];
    int top = 0;
    stack[top].node = 0;
    stack[top].first = 0;
    stack[top].count = b->triangle_count;
    stack[top++].depth = 0;
    b->node_count = 1;
    while (top > 0) {
        build_task task = stack[--top];
        fbf__bvh_node *nd = &b->nodes[task.node];
        int mid, left = b->node_count;
        if (task.depth > b->depth) b->depth = task.depth;
        if (task.count <= FBF__BVH_LEAF) {
            nd->first = task.first;
            nd->count = task.count;
            continue;
        }
        mid = choose_split(sc, b->order + task.first, task.count, task.depth);
        nd->first = left;
        nd->count = 0;
        b->node_count += 2;
        stack[top].node = left + 1;
        stack[top].first = task.first + mid;
        stack[top].count = task.count - mid;
        stack[top++].depth = task.depth + 1;
        stack[top].node = left;
        stack[top].first = task.first;
        stack[top].count = mid;
        stack[top++].depth = task.depth + 1;
    }
}

/* Centroid (3 doubles) and vertex box (6) of every triangle. */
static void centroids(const double *xyz, int nt, const int *tri, double *cent, double *tbox)
{
    int t, k;
    for (t = 0; t < nt; t++) {
        const int *v = tri + 3 * t;
        for (k = 0; k < 3; k++) {
            double a = xyz[3 * v[0] + k], b = xyz[3 * v[1] + k], c = xyz[3 * v[2] + k];
            cent[3 * t + k] = (a + b + c) / 3;
            tbox[6 * t + k] = fmin(a, fmin(b, c));
            tbox[6 * t + k + 3] = fmax(a, fmax(b, c));
        }
    }
}

static fbf_status check_build_args(const fbf__bvh *b, int nv, const double *xyz, int nt,
                                   const int *tri)
{
    int i;
    if (!b || nv < 0 || nt < 0 || (nt > 0 && (!xyz || !tri))) return FBF_E_INVALID_ARGUMENT;
    for (i = 0; i < 3 * nt; i++)
        if (tri[i] < 0 || tri[i] >= nv) return FBF_E_INVALID_ARGUMENT;
    for (i = 0; i < 3 * nt; i++) {
        const double *v = xyz + 3 * tri[i];
        if (!fbf__is_finite(v[0]) || !fbf__is_finite(v[1]) || !fbf__is_finite(v[2]))
            return FBF_E_NOT_FINITE;
    }
    return FBF_OK;
}

static fbf_status alloc_arrays(fbf__bvh *b, double **cent)
{
    const fbf_allocator *al = &b->allocator;
    size_t nt = (size_t)b->triangle_count;
    b->nodes = fbf__calloc(al, 2 * nt - 1, sizeof *b->nodes);
    b->order = fbf__calloc(al, nt, sizeof *b->order);
    b->corners = fbf__calloc(al, 3 * nt, sizeof *b->corners);
    b->tris = fbf__calloc(al, nt, sizeof *b->tris);
    *cent = fbf__calloc(al, 9 * nt, sizeof **cent); /* centroids, then vertex boxes */
    if (b->nodes && b->order && b->corners && b->tris && *cent) return FBF_OK;
    fbf__free(al, *cent);
    *cent = NULL;
    return FBF_E_NOMEM;
}

fbf_status fbf__bvh_build(fbf__bvh *bvh, int vertex_count, const double *xyz,
                          int triangle_count, const int *tri, const fbf_allocator *allocator)
{
    fbf_status st = check_build_args(bvh, vertex_count, xyz, triangle_count, tri);
    double *cent = NULL;
    split_ctx sc;
    int s;
    if (bvh) memset(bvh, 0, sizeof *bvh);
    if (st != FBF_OK) return st;
    bvh->allocator = fbf__allocator_or_default(allocator);
    bvh->vertex_count = vertex_count;
    bvh->triangle_count = triangle_count;
    if (triangle_count == 0) return FBF_OK;
    if (alloc_arrays(bvh, &cent) != FBF_OK) {
        fbf__bvh_free(bvh);
        return FBF_E_NOMEM;
    }
    sc.cent = cent;
    sc.tbox = cent + 3 * (size_t)triangle_count;
    centroids(xyz, triangle_count, tri, cent, cent + 3 * (size_t)triangle_count);
    for (s = 0; s < triangle_count; s++) bvh->order[s] = s;
    build_structure(bvh, &sc);
    fbf__free(&bvh->allocator, cent);
    for (s = 0; s < triangle_count; s++)
        memcpy(bvh->corners + 3 * s, tri + 3 * bvh->order[s], 3 * sizeof(int));
    return fbf__bvh_refit(bvh, xyz);
}

/* ---- refit ----------------------------------------------------------------------------------- */

/* Prepares the triangles of a leaf and sets its box (their R(T) boxes plus the margin). */
static void refit_leaf(fbf__bvh *b, fbf__bvh_node *nd, const double *xyz)
{
    int s, k;
    for (s = nd->first; s < nd->first + nd->count; s++) {
        const int *c = b->corners + 3 * s;
        const double *pa = xyz + 3 * c[0], *pb = xyz + 3 * c[1], *pc = xyz + 3 * c[2];
        double box[6];
        fbf__segtri_prepare(pa, pb, pc, &b->tris[s]);
        fbf__segtri_box(pa, pb, pc, &b->tris[s], box, box + 3);
        if (s == nd->first) memcpy(nd->box, box, sizeof box);
        else box_grow(nd->box, box, box + 3);
    }
    for (k = 0; k < 3; k++) {
        nd->box[k] -= b->margin;
        nd->box[k + 3] += b->margin;
    }
}

/* 64 DBL_EPSILON times the largest |coordinate| of a vertex some triangle uses. */
static double rounding_margin(const fbf__bvh *b, const double *xyz)
{
    double m = 0;
    int i;
    for (i = 0; i < 3 * b->triangle_count; i++) {
        const double *v = xyz + 3 * b->corners[i];
        m = fmax(m, fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2]))));
    }
    return 64 * DBL_EPSILON * m;
}

static int corners_finite(const fbf__bvh *b, const double *xyz)
{
    int i;
    for (i = 0; i < 3 * b->triangle_count; i++) {
        const double *v = xyz + 3 * b->corners[i];
        if (!fbf__is_finite(v[0]) || !fbf__is_finite(v[1]) || !fbf__is_finite(v[2])) return 0;
    }
    return 1;
}

fbf_status fbf__bvh_refit(fbf__bvh *bvh, const double *xyz)
{
    int n;
    if (!bvh || (bvh->triangle_count > 0 && !xyz)) return FBF_E_INVALID_ARGUMENT;
    if (bvh->node_count == 0) return FBF_OK;
    if (!corners_finite(bvh, xyz)) return FBF_E_NOT_FINITE;
    bvh->margin = rounding_margin(bvh, xyz);
    /* Children come after their parent, so a backward sweep sees them first. */
    for (n = bvh->node_count - 1; n >= 0; n--) {
        fbf__bvh_node *nd = &bvh->nodes[n];
        if (nd->count > 0) {
            refit_leaf(bvh, nd, xyz);
        } else {
            memcpy(nd->box, bvh->nodes[nd->first].box, sizeof nd->box);
            box_grow(nd->box, bvh->nodes[nd->first + 1].box, bvh->nodes[nd->first + 1].box + 3);
        }
    }
    return FBF_OK;
}

void fbf__bvh_free(fbf__bvh *bvh)
{
    if (!bvh) return;
    fbf__free(&bvh->allocator, bvh->nodes);
    fbf__free(&bvh->allocator, bvh->order);
    fbf__free(&bvh->allocator, bvh->corners);
    fbf__free(&bvh->allocator, bvh->tris);
    memset(bvh, 0, sizeof *bvh);
}

/* ---- query ----------------------------------------------------------------------------------- */

typedef struct seg_query {
    const double *p, *q;
    double inv[3];  /* 1 / (q - p) per axis; +-infinity where q - p is +-0 */
    int near[3];    /* per axis, the index into box[] of the face the segment meets first */
    int far[3];
} seg_query;

static void set_query(seg_query *s, const double *p, const double *q)
{
    int k;
    s->p = p;
    s->q = q;
    for (k = 0; k < 3; k++) {
        s->inv[k] = 1 / (q[k] - p[k]);
        s->near[k] = signbit(s->inv[k]) ? k + 3 : k;
        s->far[k] = signbit(s->inv[k]) ? k : k + 3;
    }
}

/* Slab test of the segment (t in [0, 1]) against a closed box, without branches. Along an axis
 * where q - p is 0 the products are -infinity or +infinity (outside the slab: rejected) or NaN (on
 * a face), and a NaN leaves t0 and t1 as they are: inclusive and conservative. */
static int meets_box(const seg_query *s, const double *box)
{
    double t0 = 0, t1 = 1;
    int k;
    for (k = 0; k < 3; k++) {
        double tn = (box[s->near[k]] - s->p[k]) * s->inv[k];
        double tf = (box[s->far[k]] - s->p[k]) * s->inv[k];
        t0 = tn > t0 ? tn : t0;
        t1 = tf < t1 ? tf : t1;
    }
    return t0 <= t1;
}

static int leaf_hits(const fbf__bvh *b, const fbf__bvh_node *nd, const seg_query *s, int i, int j)
{
    int slot;
    for (slot = nd->first; slot < nd->first + nd->count; slot++) {
        const int *c = b->corners + 3 * slot;
        if (c[0] == i || c[1] == i || c[2] == i || c[0] == j || c[1] == j || c[2] == j) continue;
        if (fbf__segtri_hits(&b->tris[slot], s->p, s->q)) return 1;
    }
    return 0;
}

int fbf__bvh_segment_hits(const fbf__bvh *bvh, const double p[3], const double q[3], int i,
                          int j)
{
    int stack[FBF__BVH_MAX_DEPTH + 2], top = 0;
    seg_query s;
    if (!bvh || bvh->node_count == 0) return 0;
    set_query(&s, p, q);
    if (!meets_box(&s, bvh->nodes[0].box)) return 0;
    stack[top++] = 0;
    while (top > 0) {
        const fbf__bvh_node *nd = &bvh->nodes[stack[--top]];
        if (nd->count > 0) {
            if (leaf_hits(bvh, nd, &s, i, j)) return 1;
            continue;
        }
        /* Children are tested here and only those the segment meets are pushed. */
        if (meets_box(&s, bvh->nodes[nd->first + 1].box)) stack[top++] = nd->first + 1;
        if (meets_box(&s, bvh->nodes[nd->first].box)) stack[top++] = nd->first;
    }
    return 0;
}

/* ---- fans of segments from one vertex -------------------------------------------------------- */

fbf_status fbf__bvh_fan_init(fbf__bvh_fan *fan, const fbf__bvh *bvh, int capacity,
                             const fbf_allocator *allocator)
{
    if (fan) memset(fan, 0, sizeof *fan);
    if (!fan || !bvh || capacity < 0) return FBF_E_INVALID_ARGUMENT;
    fan->allocator = fbf__allocator_or_default(allocator);
    fan->levels = bvh->depth + 1;
    fan->inv = fbf__calloc(&fan->allocator, 3 * (size_t)capacity, sizeof(double));
    fan->lists = fbf__calloc(&fan->allocator, (size_t)fan->levels * (size_t)capacity, sizeof(int));
    if (!fan->inv || !fan->lists) {
        fbf__bvh_fan_free(fan);
        return FBF_E_NOMEM;
    }
    fan->capacity = capacity;
    return FBF_OK;
}

void fbf__bvh_fan_free(fbf__bvh_fan *fan)
{
    if (!fan) return;
    fbf__free(&fan->allocator, fan->inv);
    fbf__free(&fan->allocator, fan->lists);
    memset(fan, 0, sizeof *fan);
}

/* A node of the fan's traversal: its list is lists[depth * capacity ..], depth = stack index. */
typedef struct fan_frame { int node, count, next_child; } fan_frame;

typedef struct fan_query {
    const fbf__bvh *bvh;
    const double *xyz, *p;
    int i, stride;
    const int *targets;
    const double *ix, *iy, *iz; /* the fan's inv, per axis */
    unsigned char *hit;
} fan_query;

/* 1 / d, kept finite: |d| below 1e-300 (0 included) gives +-1e300. With the box grown by the
 * margin in fan_filter, a segment flat along an axis then gets a slab interval of about
 * (-1e286, 1e286) when its origin is in the slab and a far one when it is not: no NaN, and never
 * narrower than the exact interval (conservative). */
static double finite_inverse(double d)
{
    double inv = fabs(d) < 1e-300 ? 1e300 : 1 / d;
    return fabs(inv) > 1e300 ? copysign(1e300, d) : inv;
}

static void fan_setup(fan_query *f, fbf__bvh_fan *fan, int count)
{
    int k;
    for (k = 0; k < count; k++) {
        const double *q = f->xyz + 3 * f->targets[k];
        fan->inv[k] = finite_inverse(q[0] - f->p[0]);
        fan->inv[fan->capacity + k] = finite_inverse(q[1] - f->p[1]);
        fan->inv[2 * fan->capacity + k] = finite_inverse(q[2] - f->p[2]);
        f->hit[k] = 0;
    }
    f->ix = fan->inv;
    f->iy = fan->inv + fan->capacity;
    f->iz = fan->inv + 2 * fan->capacity;
}

static double min2(double a, double b) { return a < b ? a : b; }
static double max2(double a, double b) { return a > b ? a : b; }

/* out = the segments of in[0..n-1] not hit yet whose t in [0, 1] meets the box (grown by the
 * margin once more, see finite_inverse); returns their number. Branch-free slab tests. */
static int fan_filter(const fan_query *f, const double *box, const int *in, int n, int *out)
{
    double m = f->bvh->margin;
    double lx = box[0] - f->p[0] - m, ly = box[1] - f->p[1] - m, lz = box[2] - f->p[2] - m;
    double hx = box[3] - f->p[0] + m, hy = box[4] - f->p[1] + m, hz = box[5] - f->p[2] + m;
    int s, kept = 0;
    for (s = 0; s < n; s++) {
        int k = in[s];
        double ax = lx * f->ix[k], bx = hx * f->ix[k], ay = ly * f->iy[k], by = hy * f->iy[k];
        double az = lz * f->iz[k], bz = hz * f->iz[k];
        double t0 = max2(max2(0, min2(ax, bx)), max2(min2(ay, by), min2(az, bz)));
        double t1 = min2(min2(1, max2(ax, bx)), min2(max2(ay, by), max2(az, bz)));
        out[kept] = k;
        kept += (t0 <= t1) & !f->hit[k];
    }
    return kept;
}

/* The leaf's triangles against the listed segments, one triangle at a time: the triangle's
 * incidence to i and the height of p above its plane are shared by the whole fan, so most pairs
 * cost one dot product (the plane-first rejection of fbf__segtri_hits, in its own arithmetic:
 * segtri.h's inline helpers). */
static void fan_leaf(const fan_query *f, const fbf__bvh_node *nd, const int *list, int n)
{
    int s, slot;
    for (slot = nd->first; slot < nd->first + nd->count; slot++) {
        const int *c = f->bvh->corners + 3 * slot;
        const fbf__segtri *t = &f->bvh->tris[slot];
        double hp = fbf__segtri_height(t, f->p);
        if (c[0] == f->i || c[1] == f->i || c[2] == f->i || t->degenerate) continue;
        for (s = 0; s < n; s++) {
            int k = list[s], j = f->targets[k];
            const double *q = f->xyz + 3 * j;
            if (fbf__segtri_one_side(t, hp, fbf__segtri_height(t, q))) continue;
            if (f->hit[k] || c[0] == j || c[1] == j || c[2] == j) continue;
            f->hit[k] = (unsigned char)fbf__segtri_hits(t, f->p, q);
        }
    }
}

/* Depth-first over the tree; the list of a node at depth d lives at lists + d * stride and is
 * filtered into depth d + 1 for each child in turn. */
static void fan_traverse(const fan_query *f, int *lists, int count)
{
    fan_frame stack[FBF__BVH_MAX_DEPTH + 2];
    int top = 0, n;
    for (n = 0; n < count; n++) lists[n] = n;
    n = fan_filter(f, f->bvh->nodes[0].box, lists, count, lists);
    if (n == 0) return;
    stack[0].node = 0;
    stack[0].count = n;
    stack[0].next_child = 0;
    top = 1;
    while (top > 0) {
        fan_frame *fr = &stack[top - 1];
        const fbf__bvh_node *nd = &f->bvh->nodes[fr->node];
        int *list = lists + (size_t)(top - 1) * f->stride, child;
        if (nd->count > 0 || fr->next_child == 2) {
            if (nd->count > 0) fan_leaf(f, nd, list, fr->count);
            top--;
            continue;
        }
        child = nd->first + fr->next_child++;
        n = fan_filter(f, f->bvh->nodes[child].box, list, fr->count, list + f->stride);
        if (n == 0) continue;
        stack[top].node = child;
        stack[top].count = n;
        stack[top++].next_child = 0;
    }
}

static int fan_args_ok(const fbf__bvh *bvh, const fbf__bvh_fan *fan, const double *xyz, int i,
                       int count, const int *targets, const unsigned char *hit)
{
    int k;
    if (!bvh || !fan || !xyz || count < 0 || count > fan->capacity) return 0;
    if (count > 0 && (!targets || !hit)) return 0;
    if (i < 0 || i >= bvh->vertex_count) return 0;
    if (bvh->node_count > 0 && fan->levels < bvh->depth + 1) return 0;
    for (k = 0; k < count; k++)
        if (targets[k] < 0 || targets[k] >= bvh->vertex_count) return 0;
    return 1;
}

fbf_status fbf__bvh_fan_hits(const fbf__bvh *bvh, fbf__bvh_fan *fan, const double *xyz, int i,
                             int count, const int *targets, unsigned char *hit)
{
    fan_query f;
    if (!fan_args_ok(bvh, fan, xyz, i, count, targets, hit)) return FBF_E_INVALID_ARGUMENT;
    memset(&f, 0, sizeof f);
    f.bvh = bvh;
    f.xyz = xyz;
    f.p = xyz + 3 * i;
    f.i = i;
    f.stride = fan->capacity;
    f.targets = targets;
    f.hit = hit;
    fan_setup(&f, fan, count);
    if (bvh->node_count > 0 && count > 0) fan_traverse(&f, fan->lists, count);
    return FBF_OK;
}
