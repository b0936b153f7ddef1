/* Mesh check and repair (fbf_mesh_check, fbf_mesh_repair): every problem of a mesh counted, and a
 * copy with what can be repaired repaired.
 *
 * Edges are found by sorting the triangles' edge uses (lo, hi, triangle), duplicate triangles by
 * sorting their sorted vertex triples, coincident vertices by sorting the vertices into a grid of
 * cells about merge_tolerance wide and comparing the vertices of neighbouring cells only:
 * O(F log F + N log N) (a dense cluster of vertices that do not all merge costs its size
 * squared). Coincident vertices join transitively (union-find, the lowest index the root).
 * Orientation: a breadth-first search over the edges of exactly two triangles flips a triangle
 * that runs a shared edge as its neighbour does; a component whose signed volume is then
 * negative is flipped whole. Scratch memory comes from the mesh's
 * allocator (the check) or the caller's (the repair). fbf_body_create's own validation
 * (fbf__validate_mesh) has the last word on a mesh with nothing counted. */
#include "mesh_check.h"

#include "common.h"
#include "vec3.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A triangle is degenerate when its area is at most this times the bounding box diagonal^2. */
#define DEGENERATE 1e-12
/* The most vertices or triangles: 3 per element are indexed by int. */
#define MAX_COUNT (INT_MAX / 3)
/* Grid cells are at least this fraction of the largest coordinate wide: cell numbers stay
 * within +-2^40, exact in a long long and far from overflow. */
#define CELL_RESOLUTION 9.094947017729282e-13 /* 2^-40 */

/* What the triangle-level passes decided about each triangle (TRI_UNSOUND: only for
 * fbf__mesh_sound_triangles, a non-finite corner or a degenerate triangle). */
enum { TRI_OK = 0, TRI_BAD_INDEX, TRI_REPEATED, TRI_DUPLICATE, TRI_UNSOUND };

typedef fbf__edge_use edge_use;


typedef struct cell_point {
    long long k[3]; /* grid cell */
    int v;          /* vertex */
} cell_point;

/* ---- small helpers --------------------------------------------------------------------------- */

fbf__mesh_view fbf__mesh_view_of(const fbf_mesh *m)
{
    fbf__mesh_view v;
    v.vertex_count = m->vertex_count;
    v.positions = m->positions;
    v.triangle_count = m->triangle_count;
    v.triangles = m->triangles;
    return v;
}

static const double *vertex_at(const fbf__mesh_view *m, int v)
{
    return m->positions + 3 * (size_t)v;
}

static int vertex_finite(const fbf__mesh_view *m, int v)
{
    const double *p = vertex_at(m, v);
    return fbf__is_finite(p[0]) && fbf__is_finite(p[1]) && fbf__is_finite(p[2]);
}

static int in_range(const fbf__mesh_view *m, int v) { return v >= 0 && v < m->vertex_count; }

static int triangle_in_range(const fbf__mesh_view *m, int t)
{
    const int *v = m->triangles + 3 * (size_t)t;
    return in_range(m, v[0]) && in_range(m, v[1]) && in_range(m, v[2]);
}

static int triangle_finite(const fbf__mesh_view *m, int t)
{
    const int *v = m->triangles + 3 * (size_t)t;
    return vertex_finite(m, v[0]) && vertex_finite(m, v[1]) && vertex_finite(m, v[2]);
}

static void note_triangle(fbf_mesh_report *r, int t)
{
    if (r->first_problem_triangle < 0 || t < r->first_problem_triangle)
        r->first_problem_triangle = t;
}

static void note_vertex(fbf_mesh_report *r, int v)
{
    if (r->first_problem_vertex < 0 || v < r->first_problem_vertex) r->first_problem_vertex = v;
}

/* Union-find with the lowest index as the root of each set (path halving). */
static int find(int *parent, int v)
{
    while (parent[v] != v) {
        parent[v] = parent[parent[v]];
        v = parent[v];
    }
    return v;
}

static void join(int *parent, int a, int b)
{
    a = find(parent, a);
    b = find(parent, b);
    if (a < b) parent[b] = a;
    else if (b < a) parent[a] = b;
}

static void identity(int *parent, int n)
{
    int i;
    for (i = 0; i < n; i++) parent[i] = i;
}

/* ---- arguments and the report ---------------------------------------------------------------- */

static void report_reset(fbf_mesh_report *r, const fbf_mesh *m)
{
    memset(r, 0, sizeof *r);
    r->first_problem_triangle = -1;
    r->first_problem_vertex = -1;
    if (m) {
        r->vertex_count = m->vertex_count;
        r->triangle_count = m->triangle_count;
    }
}

fbf_status fbf__mesh_arguments(const char *fn, const fbf_mesh *m, double tol, char *message,
                               size_t size)
{
    const char *what = NULL;
    if (!m) what = "mesh is NULL";
    else if (m->vertex_count < 0 || m->triangle_count < 0)
        what = "negative vertex or triangle count";
    else if (m->vertex_count > MAX_COUNT || m->triangle_count > MAX_COUNT)
        what = "more vertices or triangles than int indices allow";
    else if ((m->vertex_count > 0 && !m->positions) || (m->triangle_count > 0 && !m->triangles))
        what = "positions or triangles NULL with a nonzero count";
    else if (!(tol >= 0.0) || !fbf__is_finite(tol))
        what = "merge_tolerance must be finite and >= 0";
    if (!what) return FBF_OK;
    fbf__message(message, size, "%s: %s", fn, what);
    return FBF_E_INVALID_ARGUMENT;
}

/* ---- vertices -------------------------------------------------------------------------------- */

/* Counts the non-finite vertices and returns the bounding box diagonal of the finite ones. */
static double count_vertices(const fbf__mesh_view *m, fbf_mesh_report *r)
{
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, e[3], emax = 0.0;
    int v, c, any = 0;
    for (v = 0; v < m->vertex_count; v++) {
        const double *p = vertex_at(m, v);
        if (!vertex_finite(m, v)) {
            r->nonfinite_vertices++;
            note_vertex(r, v);
            continue;
        }
        for (c = 0; c < 3; c++) {
            lo[c] = !any || p[c] < lo[c] ? p[c] : lo[c];
            hi[c] = !any || p[c] > hi[c] ? p[c] : hi[c];
        }
        any = 1;
    }
    for (c = 0; c < 3; c++) {
        e[c] = hi[c] - lo[c];
        emax = e[c] > emax ? e[c] : emax;
    }
    if (!(emax > 0.0)) return 0.0;
    for (c = 0; c < 3; c++) e[c] /= emax; /* scaled: no overflow of the squares */
    return emax * sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
}

/* used[v] = 1 for every vertex some triangle names (the indices in range of any triangle). */
static void mark_used(const fbf__mesh_view *m, unsigned char *used)
{
    size_t k, n = 3 * (size_t)m->triangle_count;
    for (k = 0; k < n; k++)
        if (in_range(m, m->triangles[k])) used[m->triangles[k]] = 1;
}

static void count_unused(const fbf__mesh_view *m, const unsigned char *used, fbf_mesh_report *r)
{
    int v;
    for (v = 0; v < m->vertex_count; v++)
        if (!used[v]) {
            r->unused_vertices++;
            note_vertex(r, v);
        }
}

/* 1 when |p - q| <= tol, computed without overflow or underflow of the squares. */
static int within(const double *p, const double *q, double tol)
{
    double d[3], s = 0.0;
    int c;
    for (c = 0; c < 3; c++) {
        d[c] = fabs(p[c] - q[c]);
        s = d[c] > s ? d[c] : s;
    }
    if (!(s <= tol)) return 0;
    if (s == 0.0) return 1;
    for (c = 0; c < 3; c++) d[c] /= s;
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= (tol / s) * (tol / s);
}

static int compare_cell_points(const void *a, const void *b)
{
    const cell_point *p = a, *q = b;
    int c;
    for (c = 0; c < 3; c++)
        if (p->k[c] != q->k[c]) return p->k[c] < q->k[c] ? -1 : 1;
    return p->v < q->v ? -1 : p->v > q->v;
}

/* The first point at or after cell k (points sorted by cell). */
static int lower_bound(const cell_point *p, int n, const long long k[3])
{
    int lo = 0, hi = n;
    while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        int c, less = 0;
        for (c = 0; c < 3; c++)
            if (p[mid].k[c] != k[c]) {
                less = p[mid].k[c] < k[c];
                break;
            }
        if (less) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/* The grid: cells of width w; vertices within tol lie at most `reach` cells apart in each
 * coordinate. When tol is not tiny next to the coordinates, w = 0.55 tol: a cell's diagonal
 * (0.953 tol) is within tol, so a cell's vertices are joined at once (`whole`) and reach is 2;
 * else w is CELL_RESOLUTION of the largest coordinate (>= 1.001 tol), reach 1, and the vertices
 * of a cell are compared pair by pair. Either way cell numbers stay within +-2^40 (rounding of
 * x / w: below 2^-13 of a cell). */
typedef struct grid {
    double w;
    int reach, whole;
} grid;

static grid grid_for(const fbf__mesh_view *m, const cell_point *p, int n, double tol)
{
    double big = 0.0, res;
    grid g;
    int i, c;
    for (i = 0; i < n; i++)
        for (c = 0; c < 3; c++) {
            const double x = fabs(vertex_at(m, p[i].v)[c]);
            big = x > big ? x : big;
        }
    res = big * CELL_RESOLUTION;
    g.whole = 0.55 * tol > 0.0 && 0.55 * tol >= res;
    g.reach = g.whole ? 2 : 1;
    g.w = g.whole ? 0.55 * tol : (1.001 * tol > res ? 1.001 * tol : res);
    if (!(g.w > 0.0)) g.w = 1.0; /* every vertex at the origin, tol 0 */
    return g;
}

/* The end of the cell that starts at point a. */
static int cell_end(const cell_point *p, int n, int a)
{
    int b = a + 1;
    while (b < n && memcmp(p[b].k, p[a].k, sizeof p[a].k) == 0) b++;
    return b;
}

/* Joins the vertices of cells [a0, a1) and [b0, b1) (the same cell: a0 == b0) within tol. A
 * whole pair of cells is done at its first join: each cell is one set already. */
static void join_cells(const fbf__mesh_view *m, const cell_point *p, int a0, int a1, int b0,
                       int b1, double tol, int whole, int *parent)
{
    int i, j;
    if (whole && find(parent, p[a0].v) == find(parent, p[b0].v)) return;
    for (i = a0; i < a1; i++)
        for (j = a0 == b0 ? i + 1 : b0; j < b1; j++) {
            if (!whole && find(parent, p[i].v) == find(parent, p[j].v)) continue;
            if (!within(vertex_at(m, p[i].v), vertex_at(m, p[j].v), tol)) continue;
            join(parent, p[i].v, p[j].v);
            if (whole) return;
        }
}

/* Joins the cell [a0, a1) with itself and with the neighbouring cells that sort after it. */
static void join_neighbours(const fbf__mesh_view *m, const cell_point *p, int n, int a0, int a1,
                            double tol, const grid *g, int *parent)
{
    const long long *k = p[a0].k;
    int dx, dy, b0, b1;
    if (g->whole)
        for (b0 = a0 + 1; b0 < a1; b0++) join(parent, p[a0].v, p[b0].v);
    else
        join_cells(m, p, a0, a1, a0, a1, tol, 0, parent);
    for (dx = 0; dx <= g->reach; dx++)
        for (dy = -g->reach; dy <= g->reach; dy++) {
            long long at[3];
            if (dx == 0 && dy < 0) continue; /* those columns sort before this cell */
            at[0] = k[0] + dx;
            at[1] = k[1] + dy;
            at[2] = k[2] - g->reach;
            b0 = dx == 0 && dy == 0 ? a1 : lower_bound(p, n, at);
            for (; b0 < n && p[b0].k[0] == at[0] && p[b0].k[1] == at[1] &&
                   p[b0].k[2] <= k[2] + g->reach;
                 b0 = b1) {
                b1 = cell_end(p, n, b0);
                join_cells(m, p, a0, a1, b0, b1, tol, g->whole, parent);
            }
        }
}

/* parent: vertex_count entries, a union-find whose sets are the vertices in use (finite ones)
 * joined transitively when within tol; every other vertex is alone. */
static fbf_status cluster_vertices(const fbf__mesh_view *m, const unsigned char *use, double tol,
                                   const fbf_allocator *a, int *parent)
{
    cell_point *p = fbf__calloc(a, (size_t)m->vertex_count, sizeof *p);
    grid g;
    int v, c, n = 0, i, end;
    if (!p) return FBF_E_NOMEM;
    identity(parent, m->vertex_count);
    for (v = 0; v < m->vertex_count; v++)
        if (use[v] && vertex_finite(m, v)) p[n++].v = v;
    g = grid_for(m, p, n, tol);
    for (i = 0; i < n; i++)
        for (c = 0; c < 3; c++) {
            const double k = floor(vertex_at(m, p[i].v)[c] / g.w); /* |k| <= 2^40 + 1 */
            p[i].k[c] = fbf__is_finite(k) ? (long long)k : 0;
        }
    qsort(p, (size_t)n, sizeof *p, compare_cell_points);
    for (i = 0; i < n; i = end) {
        end = cell_end(p, n, i);
        join_neighbours(m, p, n, i, end, tol, &g, parent);
    }
    fbf__free(a, p);
    return FBF_OK;
}

static fbf_status count_coincident(const fbf__mesh_view *m, const unsigned char *used, double tol,
                                   const fbf_allocator *a, fbf_mesh_report *r)
{
    int *parent = fbf__calloc(a, (size_t)m->vertex_count, sizeof *parent);
    fbf_status st;
    int v;
    if (!parent) return FBF_E_NOMEM;
    st = cluster_vertices(m, used, tol, a, parent);
    for (v = 0; v < m->vertex_count && st == FBF_OK; v++)
        if (find(parent, v) != v) {
            r->coincident_vertices++;
            note_vertex(r, v);
        }
    fbf__free(a, parent);
    return st;
}

/* ---- triangles ------------------------------------------------------------------------------- */

/* 1 when the triangle's area is at most DEGENERATE diag^2 (coordinates scaled by diag). */
static int degenerate(const fbf__mesh_view *m, int t, double diag)
{
    const int *v = m->triangles + 3 * (size_t)t;
    double a[3], b[3], c[3], n[3];
    int d;
    for (d = 0; d < 3; d++) {
        a[d] = vertex_at(m, v[0])[d] / diag;
        b[d] = vertex_at(m, v[1])[d] / diag;
        c[d] = vertex_at(m, v[2])[d] / diag;
    }
    fbf__triangle_normal(a, b, c, n);
    return !(0.5 * fbf__vec3_norm(n) > DEGENERATE);
}

/* kind[t]: TRI_BAD_INDEX, TRI_REPEATED or TRI_OK; counts those and the degenerate triangles. */
static void classify_triangles(const fbf__mesh_view *m, double diag, unsigned char *kind,
                               fbf_mesh_report *r)
{
    int t;
    for (t = 0; t < m->triangle_count; t++) {
        const int *v = m->triangles + 3 * (size_t)t;
        if (!triangle_in_range(m, t)) {
            kind[t] = TRI_BAD_INDEX;
            r->bad_indices++;
        } else if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
            kind[t] = TRI_REPEATED;
            r->repeated_vertex_triangles++;
        } else if (triangle_finite(m, t) && degenerate(m, t, diag)) {
            r->degenerate_triangles++;
        } else {
            continue;
        }
        note_triangle(r, t);
    }
}

/* Marks TRI_DUPLICATE each TRI_OK triangle with the vertices of an earlier TRI_OK one; returns
 * how many through *count. */
static fbf_status mark_duplicates(const int *tri, int nt, unsigned char *kind,
                                  const fbf_allocator *a, int *count)
{
    fbf__triple *s;
    int t, n;
    fbf_status st = fbf__sorted_triples(tri, nt, kind, a, &s, &n); /* the TRI_OK (0) ones */
    *count = 0;
    if (st != FBF_OK) return st;
    for (t = 1; t < n; t++)
        if (memcmp(s[t].v, s[t - 1].v, sizeof s[t].v) == 0) {
            kind[s[t].triangle] = TRI_DUPLICATE;
            (*count)++;
        }
    fbf__free(a, s);
    return FBF_OK;
}

static int compare_edge_uses(const void *a, const void *b)
{
    const edge_use *e = a, *f = b;
    if (e->lo != f->lo) return e->lo < f->lo ? -1 : 1;
    if (e->hi != f->hi) return e->hi < f->hi ? -1 : 1;
    if (e->tri != f->tri) return e->tri < f->tri ? -1 : 1;
    return e->corner < f->corner ? -1 : e->corner > f->corner;
}

fbf_status fbf__sorted_edge_uses(const int *tri, int nt, const unsigned char *kind,
                                 const fbf_allocator *a, edge_use **out, int *count)
{
    edge_use *e = fbf__calloc(a, 3 * (size_t)nt, sizeof *e);
    int t, c, n = 0;
    *out = NULL;
    *count = 0;
    if (!e) return FBF_E_NOMEM;
    for (t = 0; t < nt; t++) {
        if (kind && kind[t] != TRI_OK) continue;
        for (c = 0; c < 3; c++) {
            const int from = tri[3 * (size_t)t + c], to = tri[3 * (size_t)t + (c + 1) % 3];
            e[n].lo = from < to ? from : to;
            e[n].hi = from < to ? to : from;
            e[n].forward = from < to;
            e[n].tri = t;
            e[n++].corner = c;
        }
    }
    qsort(e, (size_t)n, sizeof *e, compare_edge_uses);
    *out = e;
    *count = n;
    return FBF_OK;
}

int fbf__edge_run_end(const edge_use *e, int n, int start)
{
    int end = start + 1;
    while (end < n && e[end].lo == e[start].lo && e[end].hi == e[start].hi) end++;
    return end;
}

/* One edge used by e[0..count-1]: counted as boundary, non-manifold or misoriented. */
static void count_edge(const edge_use *e, int count, fbf_mesh_report *r)
{
    int k, *counter = NULL;
    if (count == 1) counter = &r->boundary_edges;
    else if (count > 2) counter = &r->nonmanifold_edges;
    else if (e[0].forward == e[1].forward) counter = &r->misoriented_edges;
    if (!counter) return;
    (*counter)++;
    for (k = 0; k < count; k++) note_triangle(r, e[k].tri);
}

/* Counts the problem edges of the TRI_OK triangles and their components (joined by shared
 * edges, whatever their number of triangles). */
static fbf_status count_edges(const fbf__mesh_view *m, const unsigned char *kind,
                              const fbf_allocator *a, fbf_mesh_report *r)
{
    int *parent = fbf__calloc(a, (size_t)m->triangle_count, sizeof *parent);
    edge_use *e = NULL;
    int n = 0, start, end, k, t;
    fbf_status st = parent ? fbf__sorted_edge_uses(m->triangles, m->triangle_count, kind, a, &e,
                                                   &n)
                           : FBF_E_NOMEM;
    if (st != FBF_OK) {
        fbf__free(a, parent);
        return st;
    }
    identity(parent, m->triangle_count);
    for (start = 0; start < n; start = end) {
        end = fbf__edge_run_end(e, n, start);
        count_edge(e + start, end - start, r);
        for (k = start + 1; k < end; k++) join(parent, e[start].tri, e[k].tri);
    }
    for (t = 0; t < m->triangle_count; t++)
        if (kind[t] == TRI_OK && find(parent, t) == t) r->components++;
    fbf__free(a, e);
    fbf__free(a, parent);
    return FBF_OK;
}

/* (a - o) . A_t: three times triangle t's signed volume from o (fbf__surface_volume's terms). */
static double volume_term(const fbf__mesh_view *m, int t, const double *o)
{
    const int *v = m->triangles + 3 * (size_t)t;
    double area[3], r[3];
    fbf__triangle_area_vector(vertex_at(m, v[0]), vertex_at(m, v[1]), vertex_at(m, v[2]), area);
    fbf__vec3_sub(vertex_at(m, v[0]), o, r);
    return fbf__vec3_dot(r, area);
}

/* The signed volume of the TRI_OK triangles with finite corners, from the first one's corner 0. */
static double enclosed_volume(const fbf__mesh_view *m, const unsigned char *kind)
{
    const double *o = NULL;
    double v = 0.0;
    int t;
    for (t = 0; t < m->triangle_count; t++) {
        if (kind[t] != TRI_OK || !triangle_finite(m, t)) continue;
        if (!o) o = vertex_at(m, m->triangles[3 * (size_t)t]);
        v += volume_term(m, t, o);
    }
    return v / 3.0;
}

fbf_status fbf__mesh_sound_triangles(const fbf__mesh_view *m, const fbf_allocator *a,
                                     unsigned char *sound, double *diag)
{
    fbf_mesh_report scratch;
    fbf_status st;
    int t, duplicates;
    report_reset(&scratch, NULL);
    memset(sound, 0, (size_t)m->triangle_count);
    *diag = count_vertices(m, &scratch);
    classify_triangles(m, *diag, sound, &scratch);
    st = mark_duplicates(m->triangles, m->triangle_count, sound, a, &duplicates);
    for (t = 0; t < m->triangle_count; t++)
        if (sound[t] == TRI_OK && (!triangle_finite(m, t) || degenerate(m, t, *diag)))
            sound[t] = TRI_UNSOUND;
    return st;
}

/* ---- the check ------------------------------------------------------------------------------- */

static int counted_problems(const fbf_mesh_report *r)
{
    return r->nonfinite_vertices || r->bad_indices || r->repeated_vertex_triangles ||
           r->degenerate_triangles || r->duplicate_triangles || r->unused_vertices ||
           r->coincident_vertices || r->boundary_edges || r->nonmanifold_edges ||
           r->misoriented_edges;
}

/* The first counted problem, in words, into r->message (the lowest-numbered triangle and
 * vertex with any problem, which need not be of that kind). */
static void describe(fbf_mesh_report *r)
{
    static const char *const what[][2] = {
        {"non-finite vertex", "non-finite vertices"},
        {"triangle with an index out of range", "triangles with an index out of range"},
        {"triangle naming a vertex twice", "triangles naming a vertex twice"},
        {"degenerate (zero-area) triangle", "degenerate (zero-area) triangles"},
        {"duplicate triangle", "duplicate triangles"},
        {"unused vertex", "unused vertices"},
        {"coincident vertex", "coincident vertices"},
        {"boundary edge (the surface has holes)", "boundary edges (the surface has holes)"},
        {"non-manifold edge", "non-manifold edges"},
        {"misoriented edge (inconsistent orientation)", "misoriented edges (inconsistent "
                                                        "orientation)"}};
    const int counts[] = {r->nonfinite_vertices,   r->bad_indices,
                          r->repeated_vertex_triangles, r->degenerate_triangles,
                          r->duplicate_triangles,  r->unused_vertices,
                          r->coincident_vertices,  r->boundary_edges,
                          r->nonmanifold_edges,    r->misoriented_edges};
    char t[64] = "", v[64] = "";
    size_t k;
    if (r->first_problem_triangle >= 0)
        fbf__message(t, sizeof t, "; first triangle with a problem %d", r->first_problem_triangle);
    if (r->first_problem_vertex >= 0)
        fbf__message(v, sizeof v, "; first vertex with a problem %d", r->first_problem_vertex);
    for (k = 0; k < sizeof counts / sizeof counts[0]; k++)
        if (counts[k]) {
            fbf__message(r->message, sizeof r->message, "%d %s%s%s", counts[k],
                         what[k][counts[k] != 1], t, v);
            return;
        }
}

/* With nothing counted: what fbf_body_create says of the mesh. */
static fbf_status final_word(const fbf__mesh_view *m, const fbf_allocator *a, fbf_mesh_report *r)
{
    if (m->vertex_count < 4 || m->triangle_count < 4) {
        fbf__message(r->message, sizeof r->message,
                     "a body needs at least 4 vertices and 4 triangles (got %d and %d)",
                     m->vertex_count, m->triangle_count);
        return FBF_E_BAD_MESH;
    }
    return fbf__validate_mesh(m, a, r->message, sizeof r->message);
}

/* Everything but the arguments: fills r (reset) and returns the check's status. */
static fbf_status check_view(const fbf__mesh_view *m, double tol, const fbf_allocator *a,
                             fbf_mesh_report *r)
{
    unsigned char *kind = fbf__calloc(a, (size_t)m->triangle_count, 1);
    unsigned char *used = fbf__calloc(a, (size_t)m->vertex_count, 1);
    fbf_status st = kind && used ? FBF_OK : FBF_E_NOMEM;
    if (st == FBF_OK) {
        const double diag = count_vertices(m, r);
        classify_triangles(m, diag, kind, r);
        st = mark_duplicates(m->triangles, m->triangle_count, kind, a, &r->duplicate_triangles);
    }
    if (st == FBF_OK) {
        int t;
        for (t = 0; t < m->triangle_count; t++)
            if (kind[t] == TRI_DUPLICATE) note_triangle(r, t);
        mark_used(m, used);
        count_unused(m, used, r);
        st = count_coincident(m, used, tol, a, r);
    }
    if (st == FBF_OK) st = count_edges(m, kind, a, r);
    if (st == FBF_OK) r->volume = enclosed_volume(m, kind);
    fbf__free(a, kind);
    fbf__free(a, used);
    if (st != FBF_OK) return st;
    if (counted_problems(r)) {
        describe(r);
        return FBF_E_BAD_MESH;
    }
    return final_word(m, a, r);
}

fbf_status fbf_mesh_check(const fbf_mesh *mesh, double merge_tolerance, fbf_mesh_report *report)
{
    fbf__mesh_view m;
    fbf_allocator a;
    fbf_status st;
    if (!report) return FBF_E_INVALID_ARGUMENT;
    report_reset(report, mesh);
    st = fbf__mesh_arguments("fbf_mesh_check", mesh, merge_tolerance, report->message,
                             sizeof report->message);
    if (st != FBF_OK) return st;
    m = fbf__mesh_view_of(mesh);
    a = fbf__allocator_or_default(&mesh->allocator);
    st = check_view(&m, merge_tolerance, &a, report);
    if (st == FBF_E_NOMEM) {
        report_reset(report, mesh);
        fbf__message(report->message, sizeof report->message, "fbf_mesh_check: out of memory");
    }
    return st;
}

/* ---- the repair ------------------------------------------------------------------------------ */

/* Scratch of the repair, freed together. */
typedef struct repair {
    const fbf__mesh_view *in;
    const fbf_allocator *a;
    unsigned char *used; /* in->vertex_count */
    int *parent;         /* in->vertex_count: coincident vertices */
    int *number;         /* in->vertex_count: the new number of a kept vertex, else -1 */
    int *tri;            /* 3 * in->triangle_count: the kept triangles, old then new numbers */
    int nt;
    unsigned char *kind; /* in->triangle_count */
} repair;

static void repair_free(repair *w)
{
    fbf__free(w->a, w->used);
    fbf__free(w->a, w->parent);
    fbf__free(w->a, w->number);
    fbf__free(w->a, w->tri);
    fbf__free(w->a, w->kind);
}

/* The triangles with indices in range, their corners moved to their clusters' lowest vertex,
 * those that then repeat a vertex or the vertices of an earlier one dropped. */
static fbf_status merge_triangles(repair *w, double tol)
{
    const fbf__mesh_view *m = w->in;
    int t, c, k, dup;
    fbf_status st;
    for (t = 0; t < m->triangle_count; t++)
        if (triangle_in_range(m, t))
            for (c = 0; c < 3; c++) w->used[m->triangles[3 * (size_t)t + c]] = 1;
    if ((st = cluster_vertices(m, w->used, tol, w->a, w->parent)) != FBF_OK) return st;
    for (t = 0; t < m->triangle_count; t++) {
        int *v = w->tri + 3 * (size_t)w->nt;
        if (!triangle_in_range(m, t)) continue;
        for (c = 0; c < 3; c++) v[c] = find(w->parent, m->triangles[3 * (size_t)t + c]);
        if (v[0] != v[1] && v[1] != v[2] && v[0] != v[2]) w->nt++;
    }
    if ((st = mark_duplicates(w->tri, w->nt, w->kind, w->a, &dup)) != FBF_OK) return st;
    for (t = 0, k = 0; t < w->nt; t++)
        if (w->kind[t] == TRI_OK) {
            memmove(w->tri + 3 * (size_t)k, w->tri + 3 * (size_t)t, 3 * sizeof(int));
            k++;
        }
    w->nt = k;
    return FBF_OK;
}

/* Numbers the vertices the kept triangles use, in their old order, and renumbers the triangles. */
static int renumber(repair *w)
{
    size_t k, n = 3 * (size_t)w->nt;
    int v, nv = 0;
    for (v = 0; v < w->in->vertex_count; v++) w->number[v] = -1;
    for (k = 0; k < n; k++) w->number[w->tri[k]] = 0;
    for (v = 0; v < w->in->vertex_count; v++)
        if (w->number[v] == 0) w->number[v] = nv++;
    for (k = 0; k < n; k++) w->tri[k] = w->number[w->tri[k]];
    return nv;
}

/* The neighbour of each triangle edge (3t + c: corner c to c + 1) across an edge of exactly two
 * triangles (-1 across the others), and whether the two run it the same way. */
static fbf_status neighbours(const fbf__mesh_view *m, const fbf_allocator *a, int *nb,
                             unsigned char *same)
{
    edge_use *e = NULL;
    int n = 0, start, end;
    size_t k;
    fbf_status st = fbf__sorted_edge_uses(m->triangles, m->triangle_count, NULL, a, &e, &n);
    if (st != FBF_OK) return st;
    for (k = 0; k < 3 * (size_t)m->triangle_count; k++) nb[k] = -1;
    for (start = 0; start < n; start = end) {
        const edge_use *u = e + start;
        end = fbf__edge_run_end(e, n, start);
        if (end - start != 2) continue;
        nb[3 * (size_t)u[0].tri + u[0].corner] = u[1].tri;
        nb[3 * (size_t)u[1].tri + u[1].corner] = u[0].tri;
        same[3 * (size_t)u[0].tri + u[0].corner] = same[3 * (size_t)u[1].tri + u[1].corner] =
            (unsigned char)(u[0].forward == u[1].forward);
    }
    fbf__free(a, e);
    return FBF_OK;
}

/* Breadth-first from triangle `seed` over nb into queue[*end...]: flip[t] makes each triangle
 * run its shared edges against its neighbours (where the component is orientable). */
static void orient_component(const int *nb, const unsigned char *same, int seed,
                             unsigned char *seen, unsigned char *flip, int *queue, int *end)
{
    int head = *end, c;
    seen[seed] = 1;
    flip[seed] = 0;
    queue[(*end)++] = seed;
    for (; head < *end; head++) {
        const int t = queue[head];
        for (c = 0; c < 3; c++) {
            const int u = nb[3 * (size_t)t + c];
            if (u < 0 || seen[u]) continue;
            seen[u] = 1;
            flip[u] = (unsigned char)(flip[t] ^ same[3 * (size_t)t + c]);
            queue[(*end)++] = u;
        }
    }
}

/* Flips the triangles of queue[start..end) whole when their signed volume is negative. */
static void orient_outward(const fbf__mesh_view *m, const int *queue, int start, int end,
                           unsigned char *flip)
{
    const double *o = vertex_at(m, m->triangles[3 * (size_t)queue[start]]);
    double v = 0.0;
    int k;
    for (k = start; k < end; k++) {
        const double term = volume_term(m, queue[k], o);
        v += flip[queue[k]] ? -term : term;
    }
    if (v < 0.0)
        for (k = start; k < end; k++) flip[queue[k]] ^= 1;
}

/* Orients the triangles of m (in place) consistently per component and outward. */
static fbf_status orient(fbf__mesh_view *m, int *tri, const fbf_allocator *a)
{
    const size_t nt = (size_t)m->triangle_count;
    int *nb = fbf__calloc(a, 3 * nt, sizeof *nb), *queue = fbf__calloc(a, nt, sizeof *queue);
    unsigned char *same = fbf__calloc(a, 3 * nt, 1), *seen = fbf__calloc(a, nt, 1);
    unsigned char *flip = fbf__calloc(a, nt, 1);
    fbf_status st = nb && queue && same && seen && flip ? FBF_OK : FBF_E_NOMEM;
    int t, end = 0;
    if (st == FBF_OK) st = neighbours(m, a, nb, same);
    for (t = 0; t < m->triangle_count && st == FBF_OK; t++) {
        const int start = end;
        if (seen[t]) continue;
        orient_component(nb, same, t, seen, flip, queue, &end);
        orient_outward(m, queue, start, end, flip);
    }
    for (t = 0; t < m->triangle_count && st == FBF_OK; t++)
        if (flip[t]) {
            const int keep = tri[3 * (size_t)t + 1];
            tri[3 * (size_t)t + 1] = tri[3 * (size_t)t + 2];
            tri[3 * (size_t)t + 2] = keep;
        }
    fbf__free(a, nb);
    fbf__free(a, queue);
    fbf__free(a, same);
    fbf__free(a, seen);
    fbf__free(a, flip);
    return st;
}

/* The repaired copy into *out (zeroed on failure). */
static fbf_status build_repaired(const fbf__mesh_view *m, double tol, const fbf_allocator *a,
                                 fbf_mesh *out)
{
    repair w;
    fbf_status st = FBF_OK;
    memset(&w, 0, sizeof w);
    w.in = m;
    w.a = a;
    w.used = fbf__calloc(a, (size_t)m->vertex_count, 1);
    w.parent = fbf__calloc(a, (size_t)m->vertex_count, sizeof *w.parent);
    w.number = fbf__calloc(a, (size_t)m->vertex_count, sizeof *w.number);
    w.tri = fbf__calloc(a, 3 * (size_t)m->triangle_count, sizeof *w.tri);
    w.kind = fbf__calloc(a, (size_t)m->triangle_count, 1);
    if (!w.used || !w.parent || !w.number || !w.tri || !w.kind) st = FBF_E_NOMEM;
    if (st == FBF_OK) st = merge_triangles(&w, tol);
    if (st == FBF_OK) st = fbf__mesh_alloc(a, renumber(&w), w.nt, out);
    if (st == FBF_OK) {
        fbf__mesh_view r;
        int v;
        for (v = 0; v < m->vertex_count; v++)
            if (w.number[v] >= 0)
                memcpy(out->positions + 3 * (size_t)w.number[v], vertex_at(m, v),
                       3 * sizeof(double));
        memcpy(out->triangles, w.tri, 3 * (size_t)w.nt * sizeof(int));
        r = fbf__mesh_view_of(out);
        st = orient(&r, out->triangles, a);
        if (st != FBF_OK) fbf_mesh_free(out);
    }
    repair_free(&w);
    return st;
}

fbf_status fbf_mesh_repair(const fbf_mesh *mesh, double merge_tolerance,
                           const fbf_allocator *allocator, fbf_mesh *out, fbf_mesh_report *after)
{
    fbf_mesh_report local;
    fbf_mesh_report *r = after ? after : &local;
    fbf__mesh_view m, result;
    fbf_allocator a;
    fbf_status st;
    report_reset(r, NULL);
    if (out) memset(out, 0, sizeof *out);
    if (!out) {
        fbf__message(r->message, sizeof r->message, "fbf_mesh_repair: out is NULL");
        return FBF_E_INVALID_ARGUMENT;
    }
    st = fbf__mesh_arguments("fbf_mesh_repair", mesh, merge_tolerance, r->message,
                             sizeof r->message);
    if (st != FBF_OK) return st;
    m = fbf__mesh_view_of(mesh);
    a = fbf__allocator_or_default(allocator);
    st = build_repaired(&m, merge_tolerance, &a, out);
    if (st == FBF_OK) {
        report_reset(r, out);
        result = fbf__mesh_view_of(out);
        st = check_view(&result, merge_tolerance, &a, r);
    }
    if (st == FBF_E_NOMEM) {
        fbf_mesh_free(out);
        report_reset(r, NULL);
        fbf__message(r->message, sizeof r->message, "fbf_mesh_repair: out of memory");
    }
    return st;
}
