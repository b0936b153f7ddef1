#include "svg.h"
#include "svg_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PANEL 420.0  /* pixels per panel, square */
#define TOP 58.0     /* title and panel labels above the panels */
#define FILL 0.84    /* the shapes fill this fraction of a panel */
#define GRID 12      /* a tool face is drawn as GRID x GRID quads (sorted with the mesh) */
#define LINE 17.0    /* caption line height */

typedef struct camera {
    double right[3], up[3], forward[3], center[3];
    double cx, cy, scale; /* the screen centre of the shapes, pixels per length unit */
} camera;

/* One thing drawn in depth order: a mesh triangle, a fixed-vertex mark, an arrow, a tool quad.
 * The triangles and quads are drawn first (farthest first), the marks and arrows after all of
 * them and after the tools' outlines (in their own depth order): no face hides a force. */
typedef enum item_kind { ITEM_TRIANGLE, ITEM_MARK, ITEM_ARROW, ITEM_QUAD } item_kind;
typedef struct item {
    double depth;
    item_kind kind;
    int index; /* triangle, vertex, vertex, quad */
    int set;   /* arrows: which set */
} item;

/* A tool quad in world coordinates and its grey. */
typedef struct quad {
    double p[4][3];
    double shade;
    int order; /* 0: sorted by depth; 1: before everything, -1: after (planes, see tool_quads) */
} quad;

/* What one panel draws: its shape, its tool poses, its quads and items. */
typedef struct panel {
    const double *xyz;
    double dx; /* the panel's left edge */
    int deformed;
    quad *quads;
    int quad_count;
    item *items;
    int item_count;
} panel;

typedef struct figure {
    const svg_scene *s;
    camera cam;
    double *mag, maxmag, arrow_scale[2], arrow_max[2], extent;
    int fixed_count;
} figure;

static const double viridis[5][3] = {
    {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalise(double v[3])
{
    double n = sqrt(dot(v, v));
    if (n > 0) v[0] /= n, v[1] /= n, v[2] /= n;
}

/* v rotated by the unit quaternion q = (x, y, z, w). */
static void rotate(const double q[4], const double v[3], double out[3])
{
    double t[3], u[3];
    int k;
    cross(q, v, t);
    for (k = 0; k < 3; k++) t[k] *= 2;
    cross(q, t, u);
    for (k = 0; k < 3; k++) out[k] = v[k] + q[3] * t[k] + u[k];
}

/* Two unit vectors that complete n to an orthonormal basis. */
static void basis(const double n[3], double e1[3], double e2[3])
{
    double a[3] = {1, 0, 0};
    if (fabs(n[0]) > 0.8) a[0] = 0, a[1] = 1;
    cross(n, a, e1);
    normalise(e1);
    cross(n, e1, e2);
}

static void project(const camera *c, const double p[3], double *x, double *y, double *depth)
{
    double d[3] = {p[0] - c->center[0], p[1] - c->center[1], p[2] - c->center[2]};
    *x = 0.5 * PANEL + c->scale * (dot(d, c->right) - c->cx);
    *y = TOP + 0.5 * PANEL - c->scale * (dot(d, c->up) - c->cy);
    if (depth) *depth = dot(d, c->forward);
}

static void box_axes(const svg_tool *t, double axes[3][3]);

/* Widens the screen box slo..shi (camera axes about c->center) to a sphere's or box's outline
 * at one pose (planes are unbounded: the shapes alone decide). */
static void fit_tool(const camera *c, const svg_tool *t, int deformed, double slo[2],
                     double shi[2])
{
    const double *at = deformed ? t->center : t->rest_center;
    double d[3], ax[3][3], r[2];
    int k, q;
    if (t->shape == SVG_TOOL_PLANE) return;
    for (k = 0; k < 3; k++) d[k] = at[k] - c->center[k];
    if (t->shape == SVG_TOOL_SPHERE) {
        r[0] = r[1] = t->radius;
    } else {
        box_axes(t, ax);
        for (q = 0, r[0] = r[1] = 0; q < 3; q++)
            r[0] += t->half[q] * fabs(dot(ax[q], c->right)),
            r[1] += t->half[q] * fabs(dot(ax[q], c->up));
    }
    slo[0] = fmin(slo[0], dot(d, c->right) - r[0]), shi[0] = fmax(shi[0], dot(d, c->right) + r[0]);
    slo[1] = fmin(slo[1], dot(d, c->up) - r[1]), shi[1] = fmax(shi[1], dot(d, c->up) + r[1]);
}

/* The camera axes; the centre and scale fit both shapes (and the bounded tools) in one panel,
 * the same for both. */
static camera make_camera(const svg_scene *s, double *extent)
{
    camera c;
    double lo[3], hi[3], slo[2] = {0, 0}, shi[2] = {0, 0};
    int i, k, n = s->vertex_count;
    for (k = 0; k < 3; k++) c.forward[k] = s->view[k];
    normalise(c.forward);
    cross(c.forward, s->up, c.right);
    if (dot(c.right, c.right) < 1e-12) basis(c.forward, c.right, c.up);
    normalise(c.right);
    cross(c.right, c.forward, c.up);
    for (k = 0; k < 3; k++) lo[k] = hi[k] = s->rest[k];
    for (i = 0; i < 2 * n; i++) {
        const double *p = i < n ? s->rest + 3 * i : s->deformed + 3 * (i - n);
        for (k = 0; k < 3; k++) lo[k] = fmin(lo[k], p[k]), hi[k] = fmax(hi[k], p[k]);
    }
    for (k = 0, *extent = 0; k < 3; k++) {
        c.center[k] = 0.5 * (lo[k] + hi[k]);
        *extent = fmax(*extent, hi[k] - lo[k]);
    }
    for (i = 0; i < 2 * n; i++) {
        const double *p = i < n ? s->rest + 3 * i : s->deformed + 3 * (i - n);
        double d[3] = {p[0] - c.center[0], p[1] - c.center[1], p[2] - c.center[2]};
        double sx = dot(d, c.right), sy = dot(d, c.up);
        slo[0] = fmin(slo[0], sx), shi[0] = fmax(shi[0], sx);
        slo[1] = fmin(slo[1], sy), shi[1] = fmax(shi[1], sy);
    }
    for (i = 0; i < 2 * s->tool_count; i++) fit_tool(&c, s->tools + i / 2, i % 2, slo, shi);
    c.cx = 0.5 * (slo[0] + shi[0]);
    c.cy = 0.5 * (slo[1] + shi[1]);
    c.scale = FILL * PANEL / fmax(fmax(shi[0] - slo[0], shi[1] - slo[1]), 1e-300);
    return c;
}

/* Viridis for t in [0, 1], dimmed by light in [0, 1]. */
static void ramp(double t, double light, int rgb[3])
{
    int s, k;
    double u;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    s = t >= 1 ? 3 : (int)(4 * t);
    u = 4 * t - s;
    for (k = 0; k < 3; k++)
        rgb[k] = (int)((viridis[s][k] + u * (viridis[s + 1][k] - viridis[s][k])) *
                       (0.45 + 0.55 * light));
}

static int by_depth(const void *a, const void *b)
{
    const item *f = a, *g = b;
    return f->depth < g->depth ? 1 : f->depth > g->depth ? -1 : 0; /* farthest first */
}

/* ---- tools as quads ------------------------------------------------------------------------ */

static void add_quad(panel *p, const camera *c, const double a[3], const double b[3],
                     const double q[3], const double d[3], int cull)
{
    quad *u = p->quads + p->quad_count;
    double e1[3], e2[3], n[3];
    int k;
    for (k = 0; k < 3; k++) {
        u->p[0][k] = a[k], u->p[1][k] = b[k], u->p[2][k] = q[k], u->p[3][k] = d[k];
        e1[k] = q[k] - a[k], e2[k] = d[k] - b[k];
    }
    cross(e1, e2, n);
    normalise(n);
    if (cull && dot(n, c->forward) >= 0) return;
    u->shade = 0.55 + 0.35 * fabs(dot(n, c->forward));
    u->order = 0;
    p->quad_count++;
}

/* A rectangle centre + s e1 + t e2 (|s| <= h1, |t| <= h2) as GRID x GRID quads. */
static void add_face(panel *p, const camera *c, const double o[3], const double e1[3],
                     const double e2[3], double h1, double h2, int cull)
{
    int i, j, k;
    for (i = 0; i < GRID; i++)
        for (j = 0; j < GRID; j++) {
            double v[4][3];
            const double s0 = -h1 + 2 * h1 * i / GRID, s1 = -h1 + 2 * h1 * (i + 1) / GRID,
                         t0 = -h2 + 2 * h2 * j / GRID, t1 = -h2 + 2 * h2 * (j + 1) / GRID;
            for (k = 0; k < 3; k++) {
                v[0][k] = o[k] + s0 * e1[k] + t0 * e2[k];
                v[1][k] = o[k] + s1 * e1[k] + t0 * e2[k];
                v[2][k] = o[k] + s1 * e1[k] + t1 * e2[k];
                v[3][k] = o[k] + s0 * e1[k] + t1 * e2[k];
            }
            add_quad(p, c, v[0], v[1], v[2], v[3], cull);
        }
}

/* The plane's patch: a square of side 1.3 extents about the shapes' centre projected on it. */
static void plane_patch(const svg_tool *t, const double at[3], const camera *c, double extent,
                        double o[3], double e1[3], double e2[3], double *h)
{
    double n[3] = {t->normal[0], t->normal[1], t->normal[2]}, d[3], along;
    int k;
    normalise(n);
    basis(n, e1, e2);
    for (k = 0; k < 3; k++) d[k] = c->center[k] - at[k];
    along = dot(d, n);
    for (k = 0; k < 3; k++) o[k] = c->center[k] - along * n[k];
    *h = 0.55 * extent;
}

static void box_axes(const svg_tool *t, double axes[3][3])
{
    int k;
    for (k = 0; k < 3; k++) {
        double e[3] = {0, 0, 0};
        e[k] = 1;
        rotate(t->rotation, e, axes[k]);
    }
}

static void tool_quads(panel *p, const svg_tool *t, const camera *c, double extent)
{
    const double *at = p->deformed ? t->center : t->rest_center;
    int f, i, j, k;
    if (t->shape == SVG_TOOL_PLANE) { /* the body is on the normal's side: a plane the camera
                                         sees from there is behind all of it, else in front */
        const int first = p->quad_count;
        double o[3], e1[3], e2[3], h;
        plane_patch(t, at, c, extent, o, e1, e2, &h);
        add_face(p, c, o, e1, e2, h, h, 0);
        for (i = first; i < p->quad_count; i++)
            p->quads[i].order = dot(c->forward, t->normal) < 0 ? 1 : -1;
    } else if (t->shape == SVG_TOOL_BOX) {
        double ax[3][3];
        box_axes(t, ax);
        for (f = 0; f < 6; f++) {
            const int a = f / 2, b = (a + 1) % 3, d = (a + 2) % 3;
            const double sign = f % 2 ? -1 : 1;
            double o[3], e1[3];
            for (k = 0; k < 3; k++) {
                o[k] = at[k] + sign * t->half[a] * ax[a][k];
                e1[k] = sign * ax[b][k];
            }
            add_face(p, c, o, e1, ax[d], t->half[b], t->half[d], 1);
        }
    } else {
        enum { LAT = 12, LON = 24 };
        const double pi = 3.14159265358979323846;
        for (i = 0; i < LAT; i++)
            for (j = 0; j < LON; j++) {
                double v[4][3];
                int q;
                for (q = 0; q < 4; q++) {
                    const double th = pi * (i + (q == 2 || q == 3)) / LAT,
                                 ph = 2 * pi * (j + (q == 1 || q == 2)) / LON;
                    v[q][0] = at[0] + t->radius * sin(th) * cos(ph);
                    v[q][1] = at[1] + t->radius * sin(th) * sin(ph);
                    v[q][2] = at[2] + t->radius * cos(th);
                }
                add_quad(p, c, v[0], v[3], v[2], v[1], 1);
            }
    }
}

/* ---- items ----------------------------------------------------------------------------------- */

static void add_item(panel *p, double depth, item_kind kind, int index, int set)
{
    item *it = p->items + p->item_count++;
    it->depth = depth, it->kind = kind, it->index = index, it->set = set;
}

static int has_vector(const double *v, int i)
{
    return v && (v[3 * i] != 0 || v[3 * i + 1] != 0 || v[3 * i + 2] != 0);
}

static void collect(const figure *fg, panel *p)
{
    const svg_scene *s = fg->s;
    const double eps = 1e-3 * fg->extent;
    double x, y, d;
    int i, k;
    for (i = 0; i < s->triangle_count; i++) {
        const int *v = s->triangles + 3 * i;
        double e1[3], e2[3], n[3], sum = 0;
        for (k = 0; k < 3; k++) {
            e1[k] = p->xyz[3 * v[1] + k] - p->xyz[3 * v[0] + k];
            e2[k] = p->xyz[3 * v[2] + k] - p->xyz[3 * v[0] + k];
        }
        cross(e1, e2, n);
        if (dot(n, fg->cam.forward) >= 0) continue; /* faces away from the camera */
        for (k = 0; k < 3; k++) project(&fg->cam, p->xyz + 3 * v[k], &x, &y, &d), sum += d;
        add_item(p, sum / 3, ITEM_TRIANGLE, i, 0);
    }
    for (i = 0; i < s->vertex_count; i++) {
        project(&fg->cam, p->xyz + 3 * i, &x, &y, &d);
        if (s->fixed && s->fixed[i]) add_item(p, d - eps, ITEM_MARK, i, 0);
        for (k = 0; k < 2 && p->deformed; k++)
            if (has_vector(s->arrows[k].vectors, i)) add_item(p, d - 2 * eps, ITEM_ARROW, i, k);
    }
    for (i = 0; i < p->quad_count; i++) {
        double sum = 0;
        for (k = 0; k < 4; k++) project(&fg->cam, p->quads[i].p[k], &x, &y, &d), sum += d;
        if (p->quads[i].order) sum = p->quads[i].order * (1e3 * fg->extent + fabs(sum / 4)) * 4;
        add_item(p, sum / 4, ITEM_QUAD, i, 0);
    }
    qsort(p->items, (size_t)p->item_count, sizeof *p->items, by_depth);
}

/* ---- drawing --------------------------------------------------------------------------------- */

static void draw_triangle(FILE *out, const figure *fg, const panel *p, int t)
{
    const int *v = fg->s->triangles + 3 * t;
    double e1[3], e2[3], n[3], x, y, light;
    int rgb[3], k;
    for (k = 0; k < 3; k++) {
        e1[k] = p->xyz[3 * v[1] + k] - p->xyz[3 * v[0] + k];
        e2[k] = p->xyz[3 * v[2] + k] - p->xyz[3 * v[0] + k];
    }
    cross(e1, e2, n);
    normalise(n);
    light = -dot(n, fg->cam.forward);
    ramp(fg->maxmag > 0 ? (fg->mag[v[0]] + fg->mag[v[1]] + fg->mag[v[2]]) / (3 * fg->maxmag) : 0,
         light, rgb);
    fprintf(out, "<polygon fill=\"rgb(%d,%d,%d)\" stroke=\"rgb(%d,%d,%d)\" stroke-width=\"0.4\" "
                 "stroke-linejoin=\"round\" points=\"", rgb[0], rgb[1], rgb[2], rgb[0], rgb[1],
            rgb[2]);
    for (k = 0; k < 3; k++) {
        project(&fg->cam, p->xyz + 3 * v[k], &x, &y, NULL);
        fprintf(out, "%.2f,%.2f ", x + p->dx, y);
    }
    fprintf(out, "\"/>\n");
}

static void draw_mark(FILE *out, const figure *fg, const panel *p, int i)
{
    double x, y;
    project(&fg->cam, p->xyz + 3 * i, &x, &y, NULL);
    fprintf(out, "<rect x=\"%.2f\" y=\"%.2f\" width=\"3.4\" height=\"3.4\" fill=\"black\"/>\n",
            x + p->dx - 1.7, y - 1.7);
}

static const char *arrow_colour[2] = {"#d62728", "#e7298a"};

/* An arrow from (x0, y0) to (x1, y1) in pixels, head 6 px long. */
static void arrow(FILE *out, double x0, double y0, double x1, double y1, const char *colour)
{
    const double len = hypot(x1 - x0, y1 - y0);
    double ux, uy, h;
    if (len < 0.5) return;
    ux = (x1 - x0) / len, uy = (y1 - y0) / len, h = fmin(6.0, 0.6 * len);
    fprintf(out, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" "
                 "stroke-width=\"1.2\"/>\n", x0, y0, x1 - 0.8 * h * ux, y1 - 0.8 * h * uy,
            colour);
    fprintf(out, "<polygon fill=\"%s\" points=\"%.2f,%.2f %.2f,%.2f %.2f,%.2f\"/>\n", colour, x1,
            y1, x1 - h * ux - 0.4 * h * uy, y1 - h * uy + 0.4 * h * ux,
            x1 - h * ux + 0.4 * h * uy, y1 - h * uy - 0.4 * h * ux);
}

static void draw_arrow(FILE *out, const figure *fg, const panel *p, int i, int set)
{
    const double *v = fg->s->arrows[set].vectors + 3 * i, *at = p->xyz + 3 * i;
    double tip[3], x0, y0, x1, y1;
    int k;
    const int in = fg->s->arrows[set].to_vertex;
    for (k = 0; k < 3; k++) tip[k] = at[k] + (in ? -1 : 1) * fg->arrow_scale[set] * v[k];
    project(&fg->cam, in ? tip : at, &x0, &y0, NULL);
    project(&fg->cam, in ? at : tip, &x1, &y1, NULL);
    arrow(out, x0 + p->dx, y0, x1 + p->dx, y1, arrow_colour[set]);
}

static void draw_quad(FILE *out, const figure *fg, const panel *p, int q)
{
    const int g = (int)(255 * p->quads[q].shade);
    double x, y;
    int k;
    fprintf(out, "<polygon fill=\"rgb(%d,%d,%d)\" fill-opacity=\"0.32\" points=\"", g, g, g);
    for (k = 0; k < 4; k++) {
        project(&fg->cam, p->quads[q].p[k], &x, &y, NULL);
        fprintf(out, "%.2f,%.2f ", x + p->dx, y);
    }
    fprintf(out, "\"/>\n");
}

static void polyline(FILE *out, const camera *c, double dx, int n, const double (*pts)[3],
                     int closed)
{
    double x, y;
    int k;
    fprintf(out, "<%s fill=\"none\" stroke=\"#333\" stroke-width=\"1.3\" points=\"",
            closed ? "polygon" : "polyline");
    for (k = 0; k < n; k++) {
        project(c, pts[k], &x, &y, NULL);
        fprintf(out, "%.2f,%.2f ", x + dx, y);
    }
    fprintf(out, "\"/>\n");
}

/* A tool's outline over everything: a plane's border (a line when seen edge-on), a box's
 * edges, a sphere's silhouette. */
static void draw_outline(FILE *out, const figure *fg, const panel *p, const svg_tool *t)
{
    const double *at = p->deformed ? t->center : t->rest_center;
    double pts[5][3], x, y;
    int k, e;
    if (t->shape == SVG_TOOL_PLANE) {
        double o[3], e1[3], e2[3], h;
        plane_patch(t, at, &fg->cam, fg->extent, o, e1, e2, &h);
        for (e = 0; e < 4; e++)
            for (k = 0; k < 3; k++)
                pts[e][k] = o[k] + h * ((e == 1 || e == 2) ? 1 : -1) * e1[k] +
                            h * (e >= 2 ? 1 : -1) * e2[k];
        polyline(out, &fg->cam, p->dx, 4, (const double(*)[3])pts, 1);
    } else if (t->shape == SVG_TOOL_BOX) {
        double ax[3][3];
        box_axes(t, ax);
        for (e = 0; e < 12; e++) { /* edge along axis a at the signs of the other two */
            const int a = e / 4, b = (a + 1) % 3, d = (a + 2) % 3;
            const double sb = e & 1 ? 1 : -1, sd = e & 2 ? 1 : -1;
            for (k = 0; k < 3; k++) {
                const double base = at[k] + sb * t->half[b] * ax[b][k] + sd * t->half[d] * ax[d][k];
                pts[0][k] = base - t->half[a] * ax[a][k];
                pts[1][k] = base + t->half[a] * ax[a][k];
            }
            polyline(out, &fg->cam, p->dx, 2, (const double(*)[3])pts, 0);
        }
    } else {
        project(&fg->cam, at, &x, &y, NULL);
        fprintf(out, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"none\" stroke=\"#333\" "
                     "stroke-width=\"1.3\"/>\n", x + p->dx, y, t->radius * fg->cam.scale);
    }
}

/* ---- the rest shape's outline over the deformed panel ---------------------------------------- */

typedef struct edge {
    int a, b, t; /* a < b, of triangle t */
} edge;

static int by_vertices(const void *x, const void *y)
{
    const edge *e = x, *f = y;
    return e->a != f->a ? (e->a < f->a ? -1 : 1) : e->b != f->b ? (e->b < f->b ? -1 : 1) : 0;
}

static int front(const figure *fg, const double *xyz, int t)
{
    const int *v = fg->s->triangles + 3 * t;
    double e1[3], e2[3], n[3];
    int k;
    for (k = 0; k < 3; k++) {
        e1[k] = xyz[3 * v[1] + k] - xyz[3 * v[0] + k];
        e2[k] = xyz[3 * v[2] + k] - xyz[3 * v[0] + k];
    }
    cross(e1, e2, n);
    return dot(n, fg->cam.forward) < 0;
}

/* The rest shape's silhouette (edges between a face toward the camera and one away) as one
 * dashed path at the deformed panel's offset. */
static void rest_outline(FILE *out, const figure *fg, double dx)
{
    const svg_scene *s = fg->s;
    const int ne = 3 * s->triangle_count;
    edge *e = malloc(sizeof *e * (size_t)(ne > 0 ? ne : 1));
    int i, k;
    if (!e) return;
    for (i = 0; i < s->triangle_count; i++)
        for (k = 0; k < 3; k++) {
            const int a = s->triangles[3 * i + k], b = s->triangles[3 * i + (k + 1) % 3];
            e[3 * i + k].a = a < b ? a : b, e[3 * i + k].b = a < b ? b : a, e[3 * i + k].t = i;
        }
    qsort(e, (size_t)ne, sizeof *e, by_vertices);
    fprintf(out, "<path fill=\"none\" stroke=\"black\" stroke-width=\"0.9\" "
                 "stroke-dasharray=\"3 2\" stroke-opacity=\"0.75\" d=\"");
    for (i = 0; i + 1 < ne; i++) {
        double x0, y0, x1, y1;
        if (e[i].a != e[i + 1].a || e[i].b != e[i + 1].b) continue;
        if (front(fg, s->rest, e[i].t) != front(fg, s->rest, e[i + 1].t)) {
            project(&fg->cam, s->rest + 3 * e[i].a, &x0, &y0, NULL);
            project(&fg->cam, s->rest + 3 * e[i].b, &x1, &y1, NULL);
            fprintf(out, "M%.2f %.2fL%.2f %.2f", x0 + dx, y0, x1 + dx, y1);
        }
        i++;
    }
    fprintf(out, "\"/>\n");
    free(e);
}

static void draw_panel(FILE *out, const figure *fg, panel *p, int clip)
{
    int i;
    fprintf(out, "<g clip-path=\"url(#panel%d)\">\n", clip);
    for (i = 0; i < p->item_count; i++) { /* the surfaces, farthest first */
        const item *it = p->items + i;
        if (it->kind == ITEM_TRIANGLE) draw_triangle(out, fg, p, it->index);
        else if (it->kind == ITEM_QUAD) draw_quad(out, fg, p, it->index);
    }
    for (i = 0; i < fg->s->tool_count; i++) draw_outline(out, fg, p, fg->s->tools + i);
    if (p->deformed && fg->s->rest_outline) rest_outline(out, fg, p->dx);
    fprintf(out, "<g class=\"marks-and-forces\">\n"); /* on top of every face */
    for (i = 0; i < p->item_count; i++) {
        const item *it = p->items + i;
        if (it->kind == ITEM_MARK) draw_mark(out, fg, p, it->index);
        else if (it->kind == ITEM_ARROW) draw_arrow(out, fg, p, it->index, it->set);
    }
    fprintf(out, "</g>\n");
    fprintf(out, "</g>\n");
}

/* ---- legend, bars ---------------------------------------------------------------------------- */

static const char *length_unit(const svg_scene *s)
{
    return s->length_unit ? s->length_unit : "(model units)";
}

/* A bar of a round length about a quarter of the panel, under the panel at x0. */
static void scale_bar(FILE *out, const figure *fg, double x0)
{
    const double len = svg_round_step(0.25 * PANEL / fg->cam.scale, 1), px = len * fg->cam.scale,
                 y = TOP + PANEL + 14;
    fprintf(out, "<path d=\"M%.2f %.2f v6 h%.2f v-6\" fill=\"none\" stroke=\"black\" "
                 "stroke-width=\"1.5\"/>\n", x0, y - 3, px);
    fprintf(out, "<text x=\"%.2f\" y=\"%.2f\" font-size=\"12\">%g ", x0 + px + 8, y + 7, len);
    svg_put_text(out, length_unit(fg->s));
    fprintf(out, "</text>\n");
}

static void colour_bar(FILE *out, const figure *fg)
{
    const double x = 2 * PANEL + 16, y0 = TOP + 60, h = PANEL - 120;
    int i, rgb[3];
    for (i = 0; i < 50; i++) {
        ramp(1 - i / 49.0, 1.0, rgb);
        fprintf(out, "<rect x=\"%.1f\" y=\"%.2f\" width=\"14\" height=\"%.2f\" "
                     "fill=\"rgb(%d,%d,%d)\"/>\n", x, y0 + h * i / 50, h / 50 + 0.3, rgb[0],
                rgb[1], rgb[2]);
    }
    fprintf(out, "<rect x=\"%.1f\" y=\"%.1f\" width=\"14\" height=\"%.1f\" fill=\"none\" "
                 "stroke=\"#333\" stroke-width=\"0.6\"/>\n", x, y0, h);
    for (i = 0; i <= 2; i++)
        fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"11\">%.3g</text>\n", x + 18,
                y0 + h * (1 - i / 2.0) + 4, fg->maxmag * i / 2);
    fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">|u|</text>\n", x, y0 - 22);
    fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"10\">", x, y0 - 9);
    svg_put_text(out, length_unit(fg->s));
    fprintf(out, "</text>\n");
}

static int legend_lines(const figure *fg)
{
    int k, n = (fg->fixed_count > 0) + (fg->s->rest_outline != 0);
    for (k = 0; k < 2; k++) n += fg->s->arrows[k].vectors && fg->arrow_max[k] > 0;
    return n;
}

static void legend(FILE *out, const figure *fg, double x, double y)
{
    const svg_scene *s = fg->s;
    int k;
    if (fg->fixed_count > 0) {
        fprintf(out, "<rect x=\"%.1f\" y=\"%.1f\" width=\"5\" height=\"5\" fill=\"black\"/>\n"
                     "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">fixed vertex (%d)</text>\n",
                x + 6, y - 8, x + 28, y, fg->fixed_count);
        y += LINE;
    }
    if (s->rest_outline) {
        fprintf(out, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\" "
                     "stroke-dasharray=\"3 2\"/>\n<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">"
                     "rest outline (in the deformed panel)</text>\n", x, y - 4, x + 22, y - 4,
                x + 28, y);
        y += LINE;
    }
    for (k = 0; k < 2; k++) {
        if (!s->arrows[k].vectors || !(fg->arrow_max[k] > 0)) continue;
        arrow(out, x, y - 4, x + 22, y - 4, arrow_colour[k]);
        fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">", x + 28, y);
        svg_put_text(out, s->arrows[k].label ? s->arrows[k].label : "force");
        fprintf(out, ", longest %.3g", fg->arrow_max[k]);
        if (s->arrows[k].unit) fputc(' ', out), svg_put_text(out, s->arrows[k].unit);
        fprintf(out, "</text>\n");
        y += LINE;
    }
}

static int state_lines(const svg_scene *s)
{
    return !isnan(s->pressure) + !isnan(s->volume_ratio);
}

static void state(FILE *out, const svg_scene *s, double x, double y)
{
    if (!isnan(s->pressure)) {
        fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">fluid pressure P = %.5g",
                x, y, s->pressure);
        if (s->pressure_unit) fputc(' ', out), svg_put_text(out, s->pressure_unit);
        fprintf(out, "</text>\n");
        y += LINE;
    }
    if (!isnan(s->volume_ratio))
        fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">V/V0 = %.10f</text>\n", x, y,
                s->volume_ratio);
}

/* ---- the figure ------------------------------------------------------------------------------ */

static void measure(figure *fg)
{
    const svg_scene *s = fg->s;
    int i, k, set;
    fg->maxmag = 0, fg->fixed_count = 0;
    for (i = 0; i < s->vertex_count; i++) {
        double sum = 0;
        for (k = 0; k < 3; k++) sum += pow(s->deformed[3 * i + k] - s->rest[3 * i + k], 2);
        fg->mag[i] = sqrt(sum);
        fg->maxmag = fmax(fg->maxmag, fg->mag[i]);
        fg->fixed_count += s->fixed && s->fixed[i];
    }
    for (set = 0; set < 2; set++) {
        const double *v = s->arrows[set].vectors;
        fg->arrow_max[set] = 0;
        for (i = 0; v && i < s->vertex_count; i++)
            fg->arrow_max[set] = fmax(fg->arrow_max[set], sqrt(dot(v + 3 * i, v + 3 * i)));
        fg->arrow_scale[set] =
            fg->arrow_max[set] > 0 ? PANEL / 8 / fg->cam.scale / fg->arrow_max[set] : 0;
    }
}

static void header(FILE *out, const svg_scene *s, double width, double height)
{
    int k;
    svg_open(out, width, height);
    fprintf(out, "<defs>");
    for (k = 0; k < 2; k++)
        fprintf(out, "<clipPath id=\"panel%d\"><rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" "
                     "height=\"%.0f\"/></clipPath>", k, k * PANEL, TOP, PANEL, PANEL);
    fprintf(out, "</defs>\n<text x=\"12\" y=\"22\" font-size=\"15\" font-weight=\"bold\">");
    svg_put_text(out, s->title);
    fprintf(out, "</text>\n");
    for (k = 0; k < 2; k++) {
        const char *label = k ? (s->deformed_label ? s->deformed_label : "deformed")
                              : (s->rest_label ? s->rest_label : "rest");
        fprintf(out, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"13\" text-anchor=\"middle\">",
                (k + 0.5) * PANEL, TOP - 10);
        svg_put_text(out, label);
        fprintf(out, "</text>\n");
    }
    fprintf(out, "<line x1=\"%.0f\" y1=\"%.0f\" x2=\"%.0f\" y2=\"%.0f\" stroke=\"#ccc\"/>\n",
            PANEL, TOP, PANEL, TOP + PANEL);
}

static int write_figure(FILE *out, figure *fg, panel pn[2])
{
    const svg_scene *s = fg->s;
    const int nl = legend_lines(fg), ns = state_lines(s), lines = nl > ns ? nl : ns;
    const double width = 2 * PANEL + 90,
                 height = TOP + PANEL + 34 + LINE * lines + (s->note ? LINE : 0) + 8;
    int k;
    header(out, s, width, height);
    for (k = 0; k < 2; k++) {
        collect(fg, pn + k);
        draw_panel(out, fg, pn + k, k);
        scale_bar(out, fg, pn[k].dx + 16);
    }
    colour_bar(out, fg);
    legend(out, fg, 16, TOP + PANEL + 40);
    state(out, s, PANEL + 16, TOP + PANEL + 40);
    if (s->note) {
        fprintf(out, "<text x=\"16\" y=\"%.1f\" font-size=\"11\" fill=\"#444\">",
                TOP + PANEL + 40 + LINE * lines);
        svg_put_text(out, s->note);
        fprintf(out, "</text>\n");
    }
    fprintf(out, "</svg>\n");
    return ferror(out) ? -1 : 0;
}

void svg_scene_init(svg_scene *scene)
{
    memset(scene, 0, sizeof *scene);
    scene->view[0] = -1, scene->view[1] = 2, scene->view[2] = -0.4;
    scene->up[2] = 1;
    scene->pressure = scene->volume_ratio = NAN;
    scene->rest_outline = 1;
}

int svg_write_scene(const char *path, const svg_scene *s)
{
    const size_t n = (size_t)s->vertex_count, per_tool = 6 * GRID * GRID + 12 * 24;
    const size_t quads = per_tool * (size_t)(s->tool_count > 0 ? s->tool_count : 0);
    const size_t items = (size_t)s->triangle_count + 3 * n + quads;
    figure fg;
    panel pn[2];
    FILE *out = NULL;
    int k, rc = -1;
    memset(pn, 0, sizeof pn);
    fg.s = s;
    fg.cam = make_camera(s, &fg.extent);
    fg.mag = malloc(sizeof *fg.mag * (n ? n : 1));
    for (k = 0; k < 2; k++) {
        pn[k].xyz = k ? s->deformed : s->rest, pn[k].dx = k * PANEL, pn[k].deformed = k;
        pn[k].quads = malloc(sizeof *pn[k].quads * (quads ? quads : 1));
        pn[k].items = malloc(sizeof *pn[k].items * items);
    }
    if (fg.mag && pn[0].quads && pn[1].quads && pn[0].items && pn[1].items &&
        (out = fopen(path, "w"))) {
        measure(&fg);
        for (k = 0; k < 2 * s->tool_count; k++)
            tool_quads(pn + k % 2, s->tools + k / 2, &fg.cam, fg.extent);
        rc = write_figure(out, &fg, pn);
    }
    if (out && fclose(out) != 0) rc = -1;
    for (k = 0; k < 2; k++) free(pn[k].quads), free(pn[k].items);
    free(fg.mag);
    return rc;
}

int svg_write_pair(const char *path, const char *title, int vertex_count, const double *rest,
                   const double *deformed, int triangle_count, const int *triangles,
                   const double view[3], const double up[3])
{
    svg_scene s;
    svg_scene_init(&s);
    s.title = title;
    s.vertex_count = vertex_count, s.rest = rest, s.deformed = deformed;
    s.triangle_count = triangle_count, s.triangles = triangles;
    memcpy(s.view, view, sizeof s.view);
    memcpy(s.up, up, sizeof s.up);
    return svg_write_scene(path, &s);
}
