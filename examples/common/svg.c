#include "svg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define PANEL 400.0 /* pixels per panel */

typedef struct camera {
    double right[3], up[3], forward[3];
    double center[3], scale;
} camera;

typedef struct face {
    int t;
    double depth;
} face;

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

/* An orthographic camera looking along view, with world `up` up on the page where possible. */
static camera make_camera(const double view[3], const double up[3], int n, const double *a,
                          const double *b)
{
    camera c;
    double z[3] = {up[0], up[1], up[2]}, lo[3], hi[3], extent = 0;
    int i, k;
    for (k = 0; k < 3; k++) c.forward[k] = view[k];
    normalise(c.forward);
    cross(c.forward, z, c.right);
    if (dot(c.right, c.right) < 1e-12) c.right[0] = 1, c.right[1] = c.right[2] = 0;
    normalise(c.right);
    cross(c.right, c.forward, c.up);
    for (k = 0; k < 3; k++) lo[k] = hi[k] = a[k];
    for (i = 0; i < 2 * n; i++) {
        const double *p = i < n ? a + 3 * i : b + 3 * (i - n);
        for (k = 0; k < 3; k++) {
            if (p[k] < lo[k]) lo[k] = p[k];
            if (p[k] > hi[k]) hi[k] = p[k];
        }
    }
    for (k = 0; k < 3; k++) {
        c.center[k] = 0.5 * (lo[k] + hi[k]);
        if (hi[k] - lo[k] > extent) extent = hi[k] - lo[k];
    }
    c.scale = 0.8 * PANEL / (extent > 0 ? extent * 1.2 : 1.0);
    return c;
}

static void project(const camera *c, const double p[3], double *x, double *y, double *depth)
{
    double d[3] = {p[0] - c->center[0], p[1] - c->center[1], p[2] - c->center[2]};
    *x = 0.5 * PANEL + c->scale * dot(d, c->right);
    *y = 0.5 * PANEL + 40 - c->scale * dot(d, c->up);
    *depth = dot(d, c->forward);
}

/* Colour ramp dark blue -> teal -> yellow for t in [0, 1], dimmed by light in [0, 1]. */
static void ramp(double t, double light, int rgb[3])
{
    static const double stops[3][3] = {{40, 40, 140}, {30, 160, 150}, {250, 220, 40}};
    int k, s = t < 0.5 ? 0 : 1;
    double u = t < 0.5 ? 2 * t : 2 * t - 1;
    if (t < 0) u = 0, s = 0;
    if (t > 1) u = 1, s = 1;
    for (k = 0; k < 3; k++)
        rgb[k] = (int)((stops[s][k] + u * (stops[s + 1][k] - stops[s][k])) * (0.35 + 0.65 * light));
}

static int by_depth(const void *a, const void *b)
{
    const face *f = a, *g = b;
    return f->depth < g->depth ? 1 : f->depth > g->depth ? -1 : 0; /* farthest first */
}

static void draw_panel(FILE *out, const camera *c, double dx, const double *xyz, int nt,
                       const int *tri, const double *mag, double maxmag, face *faces)
{
    int i, k, drawn = 0;
    for (i = 0; i < nt; i++) {
        double x, y, d, sum = 0, e1[3], e2[3], n[3];
        const double *p0 = xyz + 3 * tri[3 * i], *p1 = xyz + 3 * tri[3 * i + 1],
                     *p2 = xyz + 3 * tri[3 * i + 2];
        for (k = 0; k < 3; k++) e1[k] = p1[k] - p0[k], e2[k] = p2[k] - p0[k];
        cross(e1, e2, n);
        if (dot(n, c->forward) >= 0) continue; /* faces away from the camera */
        for (k = 0; k < 3; k++) {
            project(c, xyz + 3 * tri[3 * i + k], &x, &y, &d);
            sum += d;
        }
        faces[drawn].t = i;
        faces[drawn++].depth = sum / 3;
    }
    qsort(faces, (size_t)drawn, sizeof *faces, by_depth);
    for (i = 0; i < drawn; i++) {
        const int *v = tri + 3 * faces[i].t;
        double e1[3], e2[3], n[3], light, x, y, d;
        int rgb[3];
        for (k = 0; k < 3; k++) {
            e1[k] = xyz[3 * v[1] + k] - xyz[3 * v[0] + k];
            e2[k] = xyz[3 * v[2] + k] - xyz[3 * v[0] + k];
        }
        cross(e1, e2, n);
        normalise(n);
        light = -dot(n, c->forward);
        ramp(maxmag > 0 ? (mag[v[0]] + mag[v[1]] + mag[v[2]]) / (3 * maxmag) : 0, light, rgb);
        fprintf(out, "<polygon fill=\"rgb(%d,%d,%d)\" stroke=\"rgb(%d,%d,%d)\" "
                     "stroke-width=\"0.3\" points=\"", rgb[0], rgb[1], rgb[2], rgb[0], rgb[1],
                rgb[2]);
        for (k = 0; k < 3; k++) {
            project(c, xyz + 3 * v[k], &x, &y, &d);
            fprintf(out, "%.2f,%.2f ", x + dx, y);
        }
        fprintf(out, "\"/>\n");
    }
}

static void colour_bar(FILE *out, double maxmag)
{
    int i, rgb[3];
    for (i = 0; i < 20; i++) {
        ramp(i / 19.0, 1.0, rgb);
        fprintf(out, "<rect x=\"%.1f\" y=\"%.1f\" width=\"18\" height=\"15\" "
                     "fill=\"rgb(%d,%d,%d)\"/>\n", 2 * PANEL + 10, 420 - 15.0 * i, rgb[0], rgb[1],
                rgb[2]);
    }
    fprintf(out, "<text x=\"%.1f\" y=\"448\" font-size=\"11\">0</text>\n", 2 * PANEL + 10);
    fprintf(out, "<text x=\"%.1f\" y=\"120\" font-size=\"11\">%.3g</text>\n", 2 * PANEL + 5,
            maxmag);
    fprintf(out, "<text x=\"%.1f\" y=\"104\" font-size=\"11\">|u|</text>\n", 2 * PANEL + 10);
}

int svg_write_pair(const char *path, const char *title, int vertex_count, const double *rest,
                   const double *deformed, int triangle_count, const int *triangles,
                   const double view[3], const double up[3])
{
    camera c = make_camera(view, up, vertex_count, rest, deformed);
    double *mag = malloc(sizeof *mag * (size_t)vertex_count), maxmag = 0;
    face *faces = malloc(sizeof *faces * (size_t)triangle_count);
    FILE *out = fopen(path, "w");
    int i, k;
    if (!mag || !faces || !out) {
        free(mag);
        free(faces);
        if (out) fclose(out);
        return -1;
    }
    for (i = 0; i < vertex_count; i++) {
        double s = 0;
        for (k = 0; k < 3; k++) s += pow(deformed[3 * i + k] - rest[3 * i + k], 2);
        mag[i] = sqrt(s);
        if (mag[i] > maxmag) maxmag = mag[i];
    }
    fprintf(out, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\">\n"
                 "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
            (int)(2 * PANEL + 60), (int)(PANEL + 60));
    fprintf(out, "<text x=\"10\" y=\"20\" font-size=\"14\">%s</text>\n", title);
    fprintf(out, "<text x=\"%.0f\" y=\"40\" font-size=\"12\">rest</text>\n", 0.5 * PANEL - 12);
    fprintf(out, "<text x=\"%.0f\" y=\"40\" font-size=\"12\">deformed</text>\n", 1.5 * PANEL - 25);
    draw_panel(out, &c, 0, rest, triangle_count, triangles, mag, maxmag, faces);
    draw_panel(out, &c, PANEL, deformed, triangle_count, triangles, mag, maxmag, faces);
    colour_bar(out, maxmag);
    fprintf(out, "</svg>\n");
    free(mag);
    free(faces);
    return fclose(out) == 0 ? 0 : -1;
}

/* Round ticks for [lo, hi]: a step of 1, 2 or 5 times a power of ten giving 4 to 10 intervals,
 * lo and hi widened to multiples of it. */
static double ticks(double *lo, double *hi)
{
    double span = *hi - *lo, p, step;
    if (!(span > 0)) { /* one value: a unit (or its own size) around it */
        span = fabs(*hi) > 0 ? fabs(*hi) : 1;
        *lo -= span / 2, *hi += span / 2;
    }
    p = pow(10, floor(log10(span / 5)));
    step = span / p < 10 ? p : span / p < 20 ? 2 * p : 5 * p;
    *lo = step * floor(*lo / step + 1e-9);
    *hi = step * ceil(*hi / step - 1e-9);
    return step;
}

int svg_write_curve(const char *path, const char *title, const char *xlabel, const char *ylabel,
                    int n, const double *x, const double *y)
{
    const double W = 640, H = 440, L = 75, R = W - 25, T = 45, B = H - 55;
    double x0, x1, y0 = 0, y1 = 0, dx, dy, v;
    FILE *out;
    int i;
    if (n < 1 || !(out = fopen(path, "w"))) return -1;
    for (x0 = x1 = x[0], i = 0; i < n; i++) {
        x0 = fmin(x0, x[i]), x1 = fmax(x1, x[i]);
        y0 = fmin(y0, y[i]), y1 = fmax(y1, y[i]); /* the y axis starts at 0 */
    }
    dx = ticks(&x0, &x1);
    dy = ticks(&y0, &y1);
#define PX(a) (L + ((a) - x0) / (x1 - x0) * (R - L))
#define PY(a) (B - ((a) - y0) / (y1 - y0) * (B - T))
    fprintf(out, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\">\n"
                 "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
                 "<text x=\"10\" y=\"20\" font-size=\"14\">%s</text>\n", W, H, title);
    for (i = 0; (v = x0 + i * dx) <= x1 + 1e-9 * dx; i++)
        fprintf(out, "<line x1=\"%.2f\" y1=\"%.0f\" x2=\"%.2f\" y2=\"%.0f\" stroke=\"#ddd\"/>\n"
                     "<text x=\"%.2f\" y=\"%.0f\" font-size=\"11\" "
                     "text-anchor=\"middle\">%g</text>\n",
                PX(v), T, PX(v), B + 5, PX(v), B + 18, v);
    for (i = 0; (v = y0 + i * dy) <= y1 + 1e-9 * dy; i++)
        fprintf(out, "<line x1=\"%.0f\" y1=\"%.2f\" x2=\"%.0f\" y2=\"%.2f\" stroke=\"#ddd\"/>\n"
                     "<text x=\"%.0f\" y=\"%.2f\" font-size=\"11\" text-anchor=\"end\">%g</text>\n",
                L - 5, PY(v), R, PY(v), L - 8, PY(v) + 4, v);
    fprintf(out, "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" fill=\"none\" "
                 "stroke=\"black\"/>\n", L, T, R - L, B - T);
    fprintf(out, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\" text-anchor=\"middle\">%s</text>\n",
            0.5 * (L + R), H - 15, xlabel);
    fprintf(out, "<text font-size=\"12\" text-anchor=\"middle\" transform=\"translate(20,%.0f) "
                 "rotate(-90)\">%s</text>\n", 0.5 * (T + B), ylabel);
    fprintf(out, "<polyline fill=\"none\" stroke=\"rgb(40,40,140)\" stroke-width=\"1.5\" "
                 "points=\"");
    for (i = 0; i < n; i++) fprintf(out, "%.2f,%.2f ", PX(x[i]), PY(y[i]));
    fprintf(out, "\"/>\n");
    for (i = 0; i < n; i++)
        fprintf(out, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"3\" fill=\"rgb(30,160,150)\"/>\n",
                PX(x[i]), PY(y[i]));
#undef PX
#undef PY
    fprintf(out, "</svg>\n");
    return fclose(out) == 0 ? 0 : -1;
}
