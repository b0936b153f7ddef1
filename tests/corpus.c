/* Segmentation-style test meshes (tests/corpus.h): a label map, marching tetrahedra, decimation. */
#include "corpus.h"

#include "helpers.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* ---------------------------------------------------------------------------------------------
 * Random numbers: the tests' xorshift64 (test_uniform), so that a seed gives the same blob
 * everywhere.
 */
typedef unsigned long long rng;

/* A state of the generator for a seed: odd times odd, never 0 (xorshift's fixed point), and
 * another seed another state. */
static rng rng_of(unsigned long long seed)
{
    return (2 * seed + 1) * 0x9E3779B97F4A7C15ull;
}

/* Uniform in [lo, hi). */
static double uniform(rng *s, double lo, double hi)
{
    return lo + (hi - lo) * 0.5 * (test_uniform(s) + 1.0);
}

/* A point uniform in the unit ball of dimension dim (3 or 4), by rejection; returns |x|^2. */
static double in_ball(rng *s, double *x, int dim)
{
    double r2;
    int d;
    do {
        r2 = 0.0;
        for (d = 0; d < dim; d++) {
            x[d] = uniform(s, -1.0, 1.0);
            r2 += x[d] * x[d];
        }
    } while (r2 > 1.0 || r2 < 1e-4);
    return r2;
}

static void unit_direction(rng *s, double *x)
{
    const double r = sqrt(in_ball(s, x, 3));
    x[0] /= r, x[1] /= r, x[2] /= r;
}

/* The rows of a uniformly random rotation (a unit quaternion from the 4-ball). */
static void random_rotation(rng *s, double r[3][3])
{
    double q[4], n;
    in_ball(s, q, 4);
    n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    q[0] /= n, q[1] /= n, q[2] /= n, q[3] /= n;
    r[0][0] = 1 - 2 * (q[1] * q[1] + q[2] * q[2]);
    r[0][1] = 2 * (q[0] * q[1] - q[2] * q[3]);
    r[0][2] = 2 * (q[0] * q[2] + q[1] * q[3]);
    r[1][0] = 2 * (q[0] * q[1] + q[2] * q[3]);
    r[1][1] = 1 - 2 * (q[0] * q[0] + q[2] * q[2]);
    r[1][2] = 2 * (q[1] * q[2] - q[0] * q[3]);
    r[2][0] = 2 * (q[0] * q[2] - q[1] * q[3]);
    r[2][1] = 2 * (q[1] * q[2] + q[0] * q[3]);
    r[2][2] = 1 - 2 * (q[0] * q[0] + q[1] * q[1]);
}

/* ---------------------------------------------------------------------------------------------
 * The blob: ellipsoids and capsules, each containing the origin (the grid's centre), so that
 * their union is star-shaped about it: one piece, no handle.
 */
enum { MAX_PRIMITIVES = 5 };

typedef struct primitive {
    int capsule;
    double centre[3]; /* ellipsoid: its centre; capsule: one end (the origin) */
    double end[3];    /* capsule: the other end */
    double radius;    /* capsule */
    double axes[3][3]; /* ellipsoid: unit axes, rows */
    double radii[3];
} primitive;

/* Primitive k of the blob; R is the half-width of the box, which every primitive stays in. */
static void make_primitive(rng *s, int k, double R, primitive *p)
{
    double dir[3];
    int d;
    memset(p, 0, sizeof *p);
    if (k == 0) { /* the body: an ellipsoid about the origin */
        random_rotation(s, p->axes);
        for (d = 0; d < 3; d++) p->radii[d] = R * uniform(s, 0.35, 0.6);
        return;
    }
    unit_direction(s, dir);
    p->capsule = uniform(s, 0.0, 1.0) < 0.6;
    if (p->capsule) { /* a lobe from the origin outward */
        double len = R * uniform(s, 0.4, 0.75), reach = 0.0;
        p->radius = R * uniform(s, 0.15, 0.3);
        for (d = 0; d < 3; d++) reach = fmax(reach, fabs(dir[d]) * len + p->radius);
        if (reach > 0.9 * R) len *= (0.9 * R - p->radius) / (reach - p->radius);
        for (d = 0; d < 3; d++) p->end[d] = dir[d] * len;
    } else { /* a bulge whose centre is off the origin, which it still contains */
        double smallest = HUGE_VAL, t;
        random_rotation(s, p->axes);
        for (d = 0; d < 3; d++) smallest = fmin(smallest, p->radii[d] = R * uniform(s, 0.2, 0.45));
        t = smallest * uniform(s, 0.2, 0.85);
        for (d = 0; d < 3; d++) p->centre[d] = dir[d] * t;
    }
}

static int primitive_contains(const primitive *p, const double x[3])
{
    double sum = 0.0, v[3], w[3], t, vv = 0.0, vw = 0.0;
    int d, r;
    if (!p->capsule) {
        for (r = 0; r < 3; r++) {
            double y = 0.0;
            for (d = 0; d < 3; d++) y += p->axes[r][d] * (x[d] - p->centre[d]);
            sum += (y / p->radii[r]) * (y / p->radii[r]);
        }
        return sum <= 1.0;
    }
    for (d = 0; d < 3; d++) {
        v[d] = p->end[d] - p->centre[d];
        w[d] = x[d] - p->centre[d];
        vv += v[d] * v[d];
        vw += v[d] * w[d];
    }
    t = vv > 0.0 ? fmin(1.0, fmax(0.0, vw / vv)) : 0.0;
    for (d = 0; d < 3; d++) sum += (w[d] - t * v[d]) * (w[d] - t * v[d]);
    return sum <= p->radius * p->radius;
}

/* ---------------------------------------------------------------------------------------------
 * The label map: n[0] x n[1] x n[2] voxel centres, the outer layer the padding (always 0).
 */
typedef struct label_map {
    int n[3];
    size_t count;
    unsigned char *label;
    double h[3]; /* voxel size per axis */
} label_map;

static size_t voxel_at(const label_map *g, int i, int j, int k)
{
    return ((size_t)k * (size_t)g->n[1] + (size_t)j) * (size_t)g->n[0] + (size_t)i;
}

/* The 14 neighbours of the Freudenthal triangulation: +-d for the 7 nonzero d in {0,1}^3. */
static int neighbour(const label_map *g, size_t v, int which, size_t *out)
{
    const int code = which % 7 + 1, sign = which < 7 ? 1 : -1;
    const int i = (int)(v % (size_t)g->n[0]), j = (int)(v / (size_t)g->n[0] % (size_t)g->n[1]);
    const int k = (int)(v / ((size_t)g->n[0] * (size_t)g->n[1]));
    const int a = i + sign * (code & 1), b = j + sign * (code >> 1 & 1),
              c = k + sign * (code >> 2 & 1);
    if (a < 0 || b < 0 || c < 0 || a >= g->n[0] || b >= g->n[1] || c >= g->n[2]) return 0;
    *out = voxel_at(g, a, b, c);
    return 1;
}

/* Marks in comp[] (which holds 0 for unvisited) the voxels of label `value` reachable from
 * `start` with `id`; returns how many. queue: count entries of scratch. */
static size_t flood(const label_map *g, size_t start, unsigned char value, int id, int *comp,
                    size_t *queue)
{
    size_t head = 0, tail = 0;
    comp[start] = id;
    queue[tail++] = start;
    while (head < tail) {
        const size_t v = queue[head++];
        int w;
        for (w = 0; w < 14; w++) {
            size_t u;
            if (neighbour(g, v, w, &u) && !comp[u] && g->label[u] == value) {
                comp[u] = id;
                queue[tail++] = u;
            }
        }
    }
    return tail;
}

/* Keeps the largest inside component and fills the cavities (outside voxels the padding does
 * not reach). Returns 0, or -1 when out of memory. */
static int keep_one_piece(label_map *g, corpus_blob_info *info)
{
    int *comp = calloc(g->count, sizeof *comp), id = 0, best = 0;
    size_t *queue = malloc(g->count * sizeof *queue), v, best_size = 0;
    if (!comp || !queue) {
        free(comp);
        free(queue);
        return -1;
    }
    for (v = 0; v < g->count; v++)
        if (g->label[v] && !comp[v]) {
            const size_t size = flood(g, v, 1, ++id, comp, queue);
            if (size > best_size) best_size = size, best = id;
        }
    for (v = 0; v < g->count; v++)
        if (g->label[v] && comp[v] != best) g->label[v] = 0, info->dropped_voxels++;
    memset(comp, 0, g->count * sizeof *comp);
    (void)flood(g, 0, 0, 1, comp, queue); /* voxel 0 is padding: outside */
    for (v = 0; v < g->count; v++)
        if (!g->label[v] && !comp[v]) g->label[v] = 1, info->filled_voxels++;
    for (v = 0; v < g->count; v++) info->voxels += g->label[v];
    free(comp);
    free(queue);
    return 0;
}

/* The label map of the def's blob, in the box of half-width R centred on the grid. */
static int make_labels(const corpus_blob_def *def, label_map *g, corpus_blob_info *info)
{
    rng s = rng_of(def->seed);
    primitive p[MAX_PRIMITIVES];
    const double R = 0.5 * def->grid * def->spacing;
    int i, j, k, q;
    info->primitives = 2 + (int)uniform(&s, 0.0, MAX_PRIMITIVES - 1.0); /* 2 .. MAX */
    for (q = 0; q < info->primitives; q++) make_primitive(&s, q, R, &p[q]);
    g->h[0] = g->h[1] = def->spacing;
    g->h[2] = def->spacing * def->slice;
    g->n[0] = g->n[1] = def->grid + 2;
    g->n[2] = (int)floor(def->grid / def->slice + 0.5) + 2;
    g->count = (size_t)g->n[0] * (size_t)g->n[1] * (size_t)g->n[2];
    if (!(g->label = calloc(g->count, 1))) return -1;
    for (k = 1; k < g->n[2] - 1; k++)
        for (j = 1; j < g->n[1] - 1; j++)
            for (i = 1; i < g->n[0] - 1; i++) {
                const int ijk[3] = {i, j, k};
                double x[3];
                int d;
                for (d = 0; d < 3; d++) x[d] = (ijk[d] - 0.5 * (g->n[d] - 1)) * g->h[d];
                for (q = 0; q < info->primitives && !primitive_contains(&p[q], x); q++) continue;
                g->label[voxel_at(g, i, j, k)] = q < info->primitives;
            }
    return keep_one_piece(g, info);
}

/* ---------------------------------------------------------------------------------------------
 * Marching tetrahedra on the Freudenthal triangulation. Vertices are kept as twice their lattice
 * coordinates (integers: the midpoint of voxel centres u and w is u + w), so the orientation
 * test is exact.
 */
typedef struct surface {
    int *twice;   /* 3 per vertex */
    int vertices, vertex_cap;
    int *tri;
    int triangles, tri_cap;
    int *edge_vertex; /* per lattice point and edge direction (7): its vertex or -1 */
} surface;

static int grow(void **p, int *cap, int need, size_t item)
{
    void *q;
    int c = *cap ? *cap : 1024;
    if (need <= *cap) return 0;
    while (c < need) c *= 2;
    if (!(q = realloc(*p, (size_t)c * item))) return -1;
    *p = q;
    *cap = c;
    return 0;
}

/* The vertex on the edge from lattice point u to w (w - u in {0,1}^3), made when new; -1 when
 * out of memory. */
static int edge_vertex(const label_map *g, surface *sf, const int u[3], const int w[3])
{
    const int code = (w[0] - u[0]) | (w[1] - u[1]) << 1 | (w[2] - u[2]) << 2;
    const size_t key = voxel_at(g, u[0], u[1], u[2]) * 7 + (size_t)(code - 1);
    int d;
    if (sf->edge_vertex[key] >= 0) return sf->edge_vertex[key];
    if (grow((void **)&sf->twice, &sf->vertex_cap, 3 * (sf->vertices + 1), sizeof *sf->twice))
        return -1;
    for (d = 0; d < 3; d++) sf->twice[3 * sf->vertices + d] = u[d] + w[d];
    return sf->edge_vertex[key] = sf->vertices++;
}

/* Appends triangle (a, b, c), turned so that its normal has a positive dot with out. */
static int emit(surface *sf, int a, int b, int c, const long out[3])
{
    const int *A = sf->twice + 3 * a, *B = sf->twice + 3 * b, *C = sf->twice + 3 * c;
    long e[3], f[3], n[3], dot;
    int d, *t;
    for (d = 0; d < 3; d++) e[d] = B[d] - A[d], f[d] = C[d] - A[d];
    n[0] = e[1] * f[2] - e[2] * f[1];
    n[1] = e[2] * f[0] - e[0] * f[2];
    n[2] = e[0] * f[1] - e[1] * f[0];
    dot = n[0] * out[0] + n[1] * out[1] + n[2] * out[2];
    if (dot == 0) return -1; /* cannot happen: midpoints of a tetrahedron's edges */
    if (grow((void **)&sf->tri, &sf->tri_cap, 3 * (sf->triangles + 1), sizeof *sf->tri)) return -1;
    t = sf->tri + 3 * sf->triangles++;
    t[0] = a;
    t[1] = dot > 0 ? b : c;
    t[2] = dot > 0 ? c : b;
    return 0;
}

/* The surface in tetrahedron v[0..3] (a chain: v[q+1] - v[q] a unit vector). */
static int tetrahedron(const label_map *g, surface *sf, int v[4][3])
{
    int in[4], inside = 0, q, d, order[4], ni = 0, no = 4, m[4];
    long out[3];
    for (q = 0; q < 4; q++) {
        in[q] = g->label[voxel_at(g, v[q][0], v[q][1], v[q][2])];
        inside += in[q];
    }
    if (inside == 0 || inside == 4) return 0;
    for (q = 0; q < 4; q++) { /* the inside corners first, each group in chain order */
        if (in[q]) order[ni++] = q;
        else order[--no] = q;
    }
    if (inside == 1 || inside == 3) {
        const int lone = inside == 1 ? order[0] : order[3]; /* the corner on its own */
        int k = 0;
        for (q = 0; q < 4; q++) {
            if (q == lone) continue;
            m[k] = q < lone ? edge_vertex(g, sf, v[q], v[lone]) : edge_vertex(g, sf, v[lone], v[q]);
            if (m[k++] < 0) return -1;
        }
        for (q = 0; q < 4 && q == lone; q++) continue; /* another corner */
        for (d = 0; d < 3; d++) out[d] = inside == 1 ? v[q][d] - v[lone][d] : v[lone][d] - v[q][d];
        return emit(sf, m[0], m[1], m[2], out);
    }
    { /* two inside (a, b), two outside (c, d): the quad ac, ad, bd, bc */
        const int a = order[0], b = order[1], c = order[3], e = order[2];
        const int pairs[4][2] = {{a, c}, {a, e}, {b, e}, {b, c}};
        for (q = 0; q < 4; q++) {
            const int lo = pairs[q][0] < pairs[q][1] ? pairs[q][0] : pairs[q][1];
            const int hi = pairs[q][0] + pairs[q][1] - lo;
            if ((m[q] = edge_vertex(g, sf, v[lo], v[hi])) < 0) return -1;
        }
        for (d = 0; d < 3; d++) out[d] = v[c][d] + v[e][d] - v[a][d] - v[b][d];
        if (emit(sf, m[0], m[1], m[2], out) || emit(sf, m[0], m[2], m[3], out)) return -1;
        return 0;
    }
}

static int extract(const label_map *g, surface *sf)
{
    static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                    {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    int i, j, k, t, q;
    memset(sf, 0, sizeof *sf);
    if (!(sf->edge_vertex = malloc(g->count * 7 * sizeof *sf->edge_vertex))) return -1;
    memset(sf->edge_vertex, 0xff, g->count * 7 * sizeof *sf->edge_vertex); /* all -1 */
    for (k = 0; k + 1 < g->n[2]; k++)
        for (j = 0; j + 1 < g->n[1]; j++)
            for (i = 0; i + 1 < g->n[0]; i++) {
                int sum = 0, corner;
                for (corner = 0; corner < 8; corner++)
                    sum += g->label[voxel_at(g, i + (corner & 1), j + (corner >> 1 & 1),
                                             k + (corner >> 2))];
                if (sum == 0 || sum == 8) continue;
                for (t = 0; t < 6; t++) {
                    int v[4][3] = {{i, j, k}};
                    for (q = 1; q < 4; q++) {
                        memcpy(v[q], v[q - 1], sizeof v[q]);
                        v[q][perms[t][q - 1]]++;
                    }
                    if (tetrahedron(g, sf, v)) return -1;
                }
            }
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * Decimation: half-edge collapses in quadric-error order, with the link condition and no flips.
 */
typedef struct fan {
    int *t; /* triangles around the vertex (dead ones dropped when the fan is compacted) */
    int count, cap;
} fan;

typedef struct candidate {
    double cost;
    int keep, gone;             /* gone moves onto keep */
    unsigned keep_ver, gone_ver; /* the vertices' versions when it was pushed */
} candidate;

typedef struct decimator {
    int nv, nt, alive;
    double *x;                /* 3 nv */
    int *tri;                 /* 3 nt */
    unsigned char *dead_tri;  /* nt */
    unsigned char *dead_vert; /* nv */
    fan *fans;                /* nv */
    double *quadric;          /* 10 nv: a^2 ab ac ad b^2 bc bd c^2 cd d^2 */
    unsigned *version;        /* nv */
    unsigned char *refused;   /* nv: an edge of the vertex was refused and left the heap */
    int *mark, stamp;         /* nv */
    candidate *heap;
    int heap_count, heap_cap;
    double min_area2;         /* |n|, twice the area, below which a triangle counts as degenerate */
} decimator;

static void tri_normal(const double *a, const double *b, const double *c, double n[3])
{
    const double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double f[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[0] = e[1] * f[2] - e[2] * f[1];
    n[1] = e[2] * f[0] - e[0] * f[2];
    n[2] = e[0] * f[1] - e[1] * f[0];
}

static double quadric_cost(const double *q, const double *x)
{
    return q[0] * x[0] * x[0] + 2 * q[1] * x[0] * x[1] + 2 * q[2] * x[0] * x[2] +
           2 * q[3] * x[0] + q[4] * x[1] * x[1] + 2 * q[5] * x[1] * x[2] + 2 * q[6] * x[1] +
           q[7] * x[2] * x[2] + 2 * q[8] * x[2] + q[9];
}

static int heap_push(decimator *D, int keep, int gone)
{
    double q[10];
    candidate c;
    int i, k;
    if (grow((void **)&D->heap, &D->heap_cap, D->heap_count + 1, sizeof *D->heap)) return -1;
    for (k = 0; k < 10; k++) q[k] = D->quadric[10 * keep + k] + D->quadric[10 * gone + k];
    c.cost = quadric_cost(q, D->x + 3 * keep);
    c.keep = keep;
    c.gone = gone;
    c.keep_ver = D->version[keep];
    c.gone_ver = D->version[gone];
    for (i = D->heap_count++; i > 0 && D->heap[(i - 1) / 2].cost > c.cost; i = (i - 1) / 2)
        D->heap[i] = D->heap[(i - 1) / 2];
    D->heap[i] = c;
    return 0;
}

static candidate heap_pop(decimator *D)
{
    const candidate top = D->heap[0], last = D->heap[--D->heap_count];
    int i = 0;
    for (;;) {
        int child = 2 * i + 1;
        if (child >= D->heap_count) break;
        if (child + 1 < D->heap_count && D->heap[child + 1].cost < D->heap[child].cost) child++;
        if (D->heap[child].cost >= last.cost) break;
        D->heap[i] = D->heap[child];
        i = child;
    }
    if (D->heap_count > 0) D->heap[i] = last;
    return top;
}

static int fan_add(fan *f, int t)
{
    if (grow((void **)&f->t, &f->cap, f->count + 1, sizeof *f->t)) return -1;
    f->t[f->count++] = t;
    return 0;
}

static void fan_compact(decimator *D, int v)
{
    fan *f = &D->fans[v];
    int i, k = 0;
    for (i = 0; i < f->count; i++)
        if (!D->dead_tri[f->t[i]]) f->t[k++] = f->t[i];
    f->count = k;
}

static int has_vertex(const int *t, int v)
{
    return t[0] == v || t[1] == v || t[2] == v;
}

/* The link condition for the edge (a, b): exactly two triangles share it and the two vertices'
 * neighbours have exactly those two triangles' third corners in common. */
static int link_ok(decimator *D, int a, int b)
{
    const fan *fa = &D->fans[a], *fb = &D->fans[b];
    int i, c, shared = 0, common = 0;
    D->stamp += 2;
    for (i = 0; i < fa->count; i++) {
        const int *t = D->tri + 3 * fa->t[i];
        if (D->dead_tri[fa->t[i]]) continue;
        for (c = 0; c < 3; c++)
            if (t[c] != a) D->mark[t[c]] = D->stamp;
    }
    for (i = 0; i < fb->count; i++) {
        const int *t = D->tri + 3 * fb->t[i];
        if (D->dead_tri[fb->t[i]]) continue;
        shared += has_vertex(t, a);
        for (c = 0; c < 3; c++)
            if (t[c] != a && t[c] != b && D->mark[t[c]] == D->stamp) {
                D->mark[t[c]] = D->stamp + 1; /* counted */
                common++;
            }
    }
    return shared == 2 && common == 2;
}

/* The normal of triangle t (times twice its area) once gone has moved onto keep. */
static void moved_normal(const decimator *D, int t, int keep, int gone, double n[3])
{
    const double *p[3];
    int c;
    for (c = 0; c < 3; c++) {
        const int v = D->tri[3 * t + c];
        p[c] = D->x + 3 * (v == gone ? keep : v);
    }
    tri_normal(p[0], p[1], p[2], n);
}

/* Whether triangle t names v once gone has moved onto keep. */
static int names_moved(const decimator *D, int t, int v, int keep, int gone)
{
    int c;
    for (c = 0; c < 3; c++) {
        const int w = D->tri[3 * t + c];
        if ((w == gone ? keep : w) == v) return 1;
    }
    return 0;
}

/* The triangle other than t that shares the edge (u, v) once gone has moved onto keep (the two
 * that die are not counted), from the fan of `around` (u, or keep's and gone's when u is keep);
 * -1 if none. */
static int across(const decimator *D, int t, int u, int v, int keep, int gone)
{
    const int fans[2] = {u, u == keep ? gone : -1};
    int k, i;
    for (k = 0; k < 2 && fans[k] >= 0; k++) {
        const fan *f = &D->fans[fans[k]];
        for (i = 0; i < f->count; i++) {
            const int o = f->t[i], *w = D->tri + 3 * o;
            if (o == t || D->dead_tri[o] || (has_vertex(w, keep) && has_vertex(w, gone))) continue;
            if (names_moved(D, o, u, keep, gone) && names_moved(D, o, v, keep, gone)) return o;
        }
    }
    return -1;
}

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Whether moving gone onto keep leaves every other triangle of gone unturned (its normal not
 * against its normal before), not degenerate, and folded against none of its edge neighbours by
 * more than MAX_FOLD_DEGREES (two faces back to back make a fin of no volume). */
#define MAX_FOLD_DEGREES 120.0
static int no_flip(const decimator *D, int keep, int gone)
{
    const fan *f = &D->fans[gone];
    const double cos_fold = cos(MAX_FOLD_DEGREES * PI / 180.0);
    int i, c;
    for (i = 0; i < f->count; i++) {
        const int t = f->t[i], *v = D->tri + 3 * t;
        double n0[3], n1[3], len1;
        if (D->dead_tri[t] || has_vertex(v, keep)) continue;
        tri_normal(D->x + 3 * v[0], D->x + 3 * v[1], D->x + 3 * v[2], n0);
        moved_normal(D, t, keep, gone, n1);
        len1 = sqrt(dot3(n1, n1));
        if (dot3(n0, n1) <= 0.0 || len1 < D->min_area2) return 0;
        for (c = 0; c < 3; c++) {
            const int a = v[c] == gone ? keep : v[c], b0 = v[(c + 1) % 3];
            const int b = b0 == gone ? keep : b0, o = across(D, t, a == keep ? a : b,
                                                             a == keep ? b : a, keep, gone);
            double n2[3];
            if (o < 0) continue;
            moved_normal(D, o, keep, gone, n2);
            if (dot3(n1, n2) < cos_fold * len1 * sqrt(dot3(n2, n2))) return 0;
        }
    }
    return 1;
}

static int collapse(decimator *D, int keep, int gone)
{
    fan *f = &D->fans[gone];
    int i, c, k;
    for (i = 0; i < f->count; i++) {
        const int t = f->t[i];
        int *v = D->tri + 3 * t;
        if (D->dead_tri[t]) continue;
        if (has_vertex(v, keep)) {
            D->dead_tri[t] = 1;
            continue;
        }
        for (c = 0; c < 3; c++)
            if (v[c] == gone) v[c] = keep;
        if (fan_add(&D->fans[keep], t)) return -1;
    }
    free(f->t);
    memset(f, 0, sizeof *f);
    D->dead_vert[gone] = 1;
    D->alive--;
    for (k = 0; k < 10; k++) D->quadric[10 * keep + k] += D->quadric[10 * gone + k];
    fan_compact(D, keep);
    return 0;
}

/* The neighbours of v, the first max of them into out (marks them all); returns their number. */
static int neighbours(decimator *D, int v, int *out, int max)
{
    const fan *f = &D->fans[v];
    int i, c, n = 0;
    D->stamp += 2;
    for (i = 0; i < f->count; i++) {
        const int *t = D->tri + 3 * f->t[i];
        if (D->dead_tri[f->t[i]]) continue;
        for (c = 0; c < 3; c++)
            if (t[c] != v && D->mark[t[c]] != D->stamp) {
                D->mark[t[c]] = D->stamp;
                if (n < max) out[n] = t[c];
                n++;
            }
    }
    return n;
}

enum { MAX_RING = 256 }; /* neighbours of one vertex: far more than a label map's surface has */

/* After a collapse onto keep: keep's edges have new costs (its quadric changed), and the edges
 * of its neighbours that were refused once are candidates again (what the checks see around
 * them changed). The other entries of the neighbours stay valid. */
static int push_around(decimator *D, int keep)
{
    int ring[MAX_RING], around[MAX_RING], n, m, i, j;
    if ((n = neighbours(D, keep, ring, MAX_RING)) > MAX_RING) return -1;
    D->version[keep]++;
    for (i = 0; i < n; i++)
        if (heap_push(D, keep, ring[i]) || heap_push(D, ring[i], keep)) return -1;
    for (i = 0; i < n; i++) {
        const int v = ring[i];
        if (!D->refused[v]) continue;
        D->refused[v] = 0;
        D->version[v]++;
        if ((m = neighbours(D, v, around, MAX_RING)) > MAX_RING) return -1;
        for (j = 0; j < m; j++)
            if (heap_push(D, v, around[j]) || heap_push(D, around[j], v)) return -1;
    }
    return 0;
}

static void decimator_free(decimator *D)
{
    int v;
    for (v = 0; D->fans && v < D->nv; v++) free(D->fans[v].t);
    free(D->fans);
    free(D->dead_tri);
    free(D->dead_vert);
    free(D->quadric);
    free(D->version);
    free(D->refused);
    free(D->mark);
    free(D->heap);
}

/* Sets up D on the nv vertices x and nt triangles tri (D takes neither): fans, quadrics and
 * the first candidates. */
static int decimator_init(decimator *D, double *x, int nv, int *tri, int nt, double min_area2)
{
    int t, c, k;
    memset(D, 0, sizeof *D);
    D->nv = D->alive = nv;
    D->nt = nt;
    D->x = x;
    D->tri = tri;
    D->min_area2 = min_area2;
    D->fans = calloc((size_t)nv, sizeof *D->fans);
    D->dead_tri = calloc((size_t)nt, 1);
    D->dead_vert = calloc((size_t)nv, 1);
    D->quadric = calloc((size_t)nv * 10, sizeof *D->quadric);
    D->version = calloc((size_t)nv, sizeof *D->version);
    D->refused = calloc((size_t)nv, 1);
    D->mark = calloc((size_t)nv, sizeof *D->mark);
    if (!D->fans || !D->dead_tri || !D->dead_vert || !D->quadric || !D->version || !D->refused ||
        !D->mark)
        return -1;
    for (t = 0; t < nt; t++) {
        const int *v = tri + 3 * t;
        double n[3], len, p[4], q[10];
        tri_normal(x + 3 * v[0], x + 3 * v[1], x + 3 * v[2], n);
        len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (c = 0; c < 3; c++) p[c] = n[c] / len;
        p[3] = -(p[0] * x[3 * v[0]] + p[1] * x[3 * v[0] + 1] + p[2] * x[3 * v[0] + 2]);
        q[0] = p[0] * p[0], q[1] = p[0] * p[1], q[2] = p[0] * p[2], q[3] = p[0] * p[3];
        q[4] = p[1] * p[1], q[5] = p[1] * p[2], q[6] = p[1] * p[3];
        q[7] = p[2] * p[2], q[8] = p[2] * p[3], q[9] = p[3] * p[3];
        for (c = 0; c < 3; c++) {
            for (k = 0; k < 10; k++) D->quadric[10 * v[c] + k] += 0.5 * len * q[k];
            if (fan_add(&D->fans[v[c]], t)) return -1;
        }
    }
    for (t = 0; t < nt; t++)
        for (c = 0; c < 3; c++) {
            const int a = tri[3 * t + c], b = tri[3 * t + (c + 1) % 3];
            if (a < b && (heap_push(D, a, b) || heap_push(D, b, a))) return -1;
        }
    return 0;
}

static int decimate(decimator *D, int target, corpus_blob_info *info)
{
    while (target > 0 && D->alive > target && D->heap_count > 0) {
        const candidate c = heap_pop(D);
        if (D->dead_vert[c.keep] || D->dead_vert[c.gone] || c.keep_ver != D->version[c.keep] ||
            c.gone_ver != D->version[c.gone])
            continue;
        if (!link_ok(D, c.keep, c.gone)) {
            info->refused_link++;
            D->refused[c.keep] = D->refused[c.gone] = 1;
            continue;
        }
        if (!no_flip(D, c.keep, c.gone)) {
            info->refused_flip++;
            D->refused[c.keep] = D->refused[c.gone] = 1;
            continue;
        }
        if (collapse(D, c.keep, c.gone) || push_around(D, c.keep)) return -1;
        info->collapses++;
    }
    return 0;
}

/* The alive vertices and triangles of D into out (vertices in their order), offset by origin. */
static int decimator_output(const decimator *D, const double origin[3], fbf_mesh *out)
{
    int *map = malloc((size_t)D->nv * sizeof *map), v, t, n = 0, f = 0, c;
    for (t = 0; t < D->nt; t++) f += !D->dead_tri[t];
    out->vertex_count = D->alive;
    out->triangle_count = f;
    out->positions = malloc((size_t)D->alive * 3 * sizeof *out->positions);
    out->triangles = malloc((size_t)f * 3 * sizeof *out->triangles);
    if (!map || !out->positions || !out->triangles) {
        free(map);
        return -1;
    }
    for (v = 0; v < D->nv; v++) {
        map[v] = D->dead_vert[v] ? -1 : n++;
        if (map[v] >= 0)
            for (c = 0; c < 3; c++) out->positions[3 * map[v] + c] = D->x[3 * v + c] + origin[c];
    }
    for (t = 0, f = 0; t < D->nt; t++) {
        if (D->dead_tri[t]) continue;
        for (c = 0; c < 3; c++) out->triangles[3 * f + c] = map[D->tri[3 * t + c]];
        f++;
    }
    free(map);
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * corpus_blob.
 */
fbf_status corpus_blob(const corpus_blob_def *def, fbf_mesh *out, corpus_blob_info *info)
{
    corpus_blob_info scratch;
    label_map g;
    surface sf;
    decimator D;
    double *x = NULL, origin[3];
    rng s;
    fbf_status st = FBF_E_NOMEM;
    int v, d;
    if (!out) return FBF_E_INVALID_ARGUMENT;
    memset(out, 0, sizeof *out);
    if (!info) info = &scratch;
    memset(info, 0, sizeof *info);
    if (!def || def->grid < 8 || def->grid > 64 || !(def->slice >= 1.0 && def->slice <= 4.0) ||
        !(def->spacing > 0.0 && def->spacing < 1e6) || def->target_vertices < 0)
        return FBF_E_INVALID_ARGUMENT;
    memset(&g, 0, sizeof g);
    memset(&sf, 0, sizeof sf);
    memset(&D, 0, sizeof D);
    if (make_labels(def, &g, info) != 0) goto done;
    st = FBF_E_BAD_MESH;
    if (info->voxels == 0) goto done;
    st = FBF_E_NOMEM;
    if (extract(&g, &sf) != 0) goto done;
    info->extracted_vertices = sf.vertices;
    info->extracted_triangles = sf.triangles;
    if (!(x = malloc((size_t)sf.vertices * 3 * sizeof *x))) goto done;
    for (v = 0; v < sf.vertices; v++)
        for (d = 0; d < 3; d++) x[3 * v + d] = 0.5 * sf.twice[3 * v + d] * g.h[d];
    /* the scanner's frame: the volume somewhere in the patient, as DICOM coordinates are */
    s = rng_of(def->seed ^ 0x5EEDu);
    for (d = 0; d < 3; d++) origin[d] = uniform(&s, -2.0, 2.0) * def->grid * def->spacing;
    if (decimator_init(&D, x, sf.vertices, sf.tri, sf.triangles,
                       1e-4 * def->spacing * def->spacing) != 0 ||
        decimate(&D, def->target_vertices, info) != 0 || decimator_output(&D, origin, out) != 0) {
        fbf_mesh_free(out);
        goto done;
    }
    st = FBF_OK;
done:
    decimator_free(&D);
    free(x);
    free(sf.twice);
    free(sf.tri);
    free(sf.edge_vertex);
    free(g.label);
    return st;
}

/* ---------------------------------------------------------------------------------------------
 * corpus_measure.
 */
typedef struct half_edge {
    int lo, hi, tri;
} half_edge;

static int half_edge_cmp(const void *pa, const void *pb)
{
    const half_edge *a = pa, *b = pb;
    if (a->lo != b->lo) return a->lo < b->lo ? -1 : 1;
    if (a->hi != b->hi) return a->hi < b->hi ? -1 : 1;
    return (a->tri > b->tri) - (a->tri < b->tri);
}

static double angle_between(const double *u, const double *v)
{
    const double uv = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    const double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    const double vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    return acos(fmax(-1.0, fmin(1.0, uv / sqrt(uu * vv)))) * 180.0 / PI;
}

fbf_status corpus_measure(const fbf_mesh *m, corpus_stats *s)
{
    const int F = m->triangle_count;
    half_edge *h = malloc((size_t)F * 3 * sizeof *h);
    double *normal = malloc((size_t)F * 3 * sizeof *normal), length = 0.0;
    int t, c, i, edges = 0;
    memset(s, 0, sizeof *s);
    if (!h || !normal) {
        free(h);
        free(normal);
        return FBF_E_NOMEM;
    }
    s->min_angle = 180.0;
    for (t = 0; t < F; t++) {
        const int *v = m->triangles + 3 * t;
        double smallest = 180.0;
        for (c = 0; c < 3; c++) {
            const double *a = m->positions + 3 * v[c], *b = m->positions + 3 * v[(c + 1) % 3],
                         *o = m->positions + 3 * v[(c + 2) % 3];
            const double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            const double f[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
            smallest = fmin(smallest, angle_between(e, f));
            h[3 * t + c].lo = v[c] < v[(c + 1) % 3] ? v[c] : v[(c + 1) % 3];
            h[3 * t + c].hi = v[c] + v[(c + 1) % 3] - h[3 * t + c].lo;
            h[3 * t + c].tri = t;
        }
        tri_normal(m->positions + 3 * v[0], m->positions + 3 * v[1], m->positions + 3 * v[2],
                   normal + 3 * t);
        s->slivers += smallest < CORPUS_SLIVER_DEGREES;
        s->min_angle = fmin(s->min_angle, smallest);
    }
    qsort(h, (size_t)F * 3, sizeof *h, half_edge_cmp);
    for (i = 0; i < 3 * F; i++) {
        const int first = i;
        const double *a = m->positions + 3 * h[i].lo, *b = m->positions + 3 * h[i].hi;
        while (i + 1 < 3 * F && h[i + 1].lo == h[first].lo && h[i + 1].hi == h[first].hi) i++;
        edges++;
        length += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                       (a[2] - b[2]) * (a[2] - b[2]));
        if (i == first + 1) {
            const double turn = angle_between(normal + 3 * h[first].tri, normal + 3 * h[i].tri);
            s->creases += turn > CORPUS_CREASE_DEGREES;
            s->max_turn = fmax(s->max_turn, turn);
        }
    }
    s->euler = m->vertex_count - edges + F;
    s->mean_edge = edges ? length / edges : 0.0;
    free(h);
    free(normal);
    return FBF_OK;
}
