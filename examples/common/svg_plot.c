/* Line plots: svg_write_plot and svg_write_curve (svg.h). */
#include "svg.h"
#include "svg_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define W 660.0
#define H 440.0
#define L 86.0  /* plot box: left, right, top, bottom */
#define R (W - 24.0)
#define T 46.0
#define B (H - 58.0)

typedef struct axes {
    double x0, x1, dx, y0, y1, dy; /* ranges and tick steps (a log axis: exponents) */
    int log_x, log_y;
} axes;

static const char *series_colour[SVG_MAX_SERIES] = {"#1f4e9c", "#d95f02"};

static int usable(const svg_plot *p, int s, int i)
{
    const double x = p->series[s].x[i], y = p->series[s].y[i];
    return isfinite(x) && isfinite(y) && (!p->log_x || x > 0) && (!p->log_y || y > 0);
}

/* y exactly 0 on a log y axis (x usable): drawn at the bottom of the axis, not left out. */
static int zero_on_log(const svg_plot *p, int s, int i)
{
    const double x = p->series[s].x[i], y = p->series[s].y[i];
    return p->log_y && y == 0 && isfinite(x) && (!p->log_x || x > 0);
}

static int zeros_on_log(const svg_plot *p)
{
    int s, i, n = 0;
    for (s = 0; s < p->series_count; s++)
        for (i = 0; i < p->series[s].n; i++) n += zero_on_log(p, s, i);
    return n;
}

static double tx(const axes *a, double x)
{
    return a->log_x ? log10(x) : x;
}

static double ty(const axes *a, double y)
{
    return a->log_y ? log10(y) : y;
}

static double px(const axes *a, double x)
{
    return L + (tx(a, x) - a->x0) / (a->x1 - a->x0) * (R - L);
}

/* A log axis's range: whole decades, ticks at most 8 apart; *lo, *hi exponents. */
static double decades(double *lo, double *hi)
{
    *lo = floor(*lo), *hi = ceil(*hi);
    if (*hi <= *lo) *hi = *lo + 1;
    return ceil((*hi - *lo) / 8);
}

static double py(const axes *a, double y)
{
    return B - (ty(a, y) - a->y0) / (a->y1 - a->y0) * (B - T);
}

/* The data ranges; 0 when no point is usable. */
static int ranges(const svg_plot *p, axes *a)
{
    int s, i, any = 0;
    a->log_x = p->log_x, a->log_y = p->log_y;
    for (s = 0; s < p->series_count; s++)
        for (i = 0; i < p->series[s].n; i++) {
            double x, y;
            if (!usable(p, s, i)) continue;
            x = tx(a, p->series[s].x[i]), y = ty(a, p->series[s].y[i]);
            if (!any) a->x0 = a->x1 = x, a->y0 = a->y1 = y, any = 1;
            a->x0 = fmin(a->x0, x), a->x1 = fmax(a->x1, x);
            a->y0 = fmin(a->y0, y), a->y1 = fmax(a->y1, y);
        }
    for (s = 0; s < p->series_count; s++) /* zeros on a log y axis: their x counts */
        for (i = 0; i < p->series[s].n; i++) {
            double x;
            if (!zero_on_log(p, s, i)) continue;
            x = tx(a, p->series[s].x[i]);
            if (!any) a->x0 = a->x1 = x, a->y0 = -16, a->y1 = -15, any = 1; /* all zero */
            a->x0 = fmin(a->x0, x), a->x1 = fmax(a->x1, x);
        }
    if (!any) return 0;
    if (a->x1 == a->x0) a->x0 -= 0.5, a->x1 += 0.5;
    if (!p->log_y && p->y_from_zero) a->y0 = fmin(a->y0, 0), a->y1 = fmax(a->y1, 0);
    a->dx = p->log_x ? decades(&a->x0, &a->x1) : svg_ticks(&a->x0, &a->x1);
    a->dy = p->log_y ? decades(&a->y0, &a->y1) : svg_ticks(&a->y0, &a->y1);
    return 1;
}

/* A tick label: %g, with -0 written 0. */
static void number(FILE *out, double v, double step)
{
    fprintf(out, "%g", fabs(v) < 1e-9 * step ? 0.0 : v);
}

/* 10 to the whole exponent e in Unicode superscripts (renderers place a raised tspan in
 * different places: measured, cairosvg drew it over the tick). */
static void power_of_ten(FILE *out, double e) /* UTF-8 bytes */
{
    static const char *const digit[10] = {"\xe2\x81\xb0", "\xc2\xb9", "\xc2\xb2", "\xc2\xb3", "\xe2\x81\xb4",
                                          "\xe2\x81\xb5", "\xe2\x81\xb6", "\xe2\x81\xb7", "\xe2\x81\xb8", "\xe2\x81\xb9"};
    char text[16];
    int i;
    fprintf(out, "10");
    snprintf(text, sizeof text, "%d", (int)e);
    for (i = 0; text[i]; i++)
        fprintf(out, "%s", text[i] == '-' ? "\xe2\x81\xbb" : digit[text[i] - '0']);
}

static void grid(FILE *out, const axes *a)
{
    double v;
    int i;
    for (i = 0; (v = a->x0 + i * a->dx) <= a->x1 + 1e-9 * a->dx; i++) {
        const double x = L + (v - a->x0) / (a->x1 - a->x0) * (R - L);
        fprintf(out, "<line x1=\"%.2f\" y1=\"%.0f\" x2=\"%.2f\" y2=\"%.0f\" stroke=\"#e3e3e3\"/>\n"
                     "<line x1=\"%.2f\" y1=\"%.0f\" x2=\"%.2f\" y2=\"%.0f\" stroke=\"black\"/>\n"
                     "<text x=\"%.2f\" y=\"%.0f\" font-size=\"12\" text-anchor=\"middle\">",
                x, T, x, B, x, B, x, B + 5, x, B + 19);
        if (a->log_x) power_of_ten(out, v);
        else number(out, v, a->dx);
        fprintf(out, "</text>\n");
    }
    for (i = 0; (v = a->y0 + i * a->dy) <= a->y1 + 1e-9 * a->dy; i++) {
        const double y = B - (v - a->y0) / (a->y1 - a->y0) * (B - T);
        fprintf(out, "<line x1=\"%.0f\" y1=\"%.2f\" x2=\"%.0f\" y2=\"%.2f\" stroke=\"#e3e3e3\"/>\n"
                     "<line x1=\"%.0f\" y1=\"%.2f\" x2=\"%.0f\" y2=\"%.2f\" stroke=\"black\"/>\n"
                     "<text x=\"%.0f\" y=\"%.2f\" font-size=\"12\" text-anchor=\"end\">",
                L, y, R, y, L - 5, y, L, y, L - 8, y + 4);
        if (a->log_y) power_of_ten(out, v);
        else number(out, v, a->dy);
        fprintf(out, "</text>\n");
    }
    fprintf(out, "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" fill=\"none\" "
                 "stroke=\"black\"/>\n", L, T, R - L, B - T);
}

static void labels(FILE *out, const svg_plot *p)
{
    fprintf(out, "<text x=\"12\" y=\"24\" font-size=\"15\" font-weight=\"bold\">");
    svg_put_text(out, p->title);
    fprintf(out, "</text>\n<text x=\"%.0f\" y=\"%.0f\" font-size=\"13\" "
                 "text-anchor=\"middle\">", 0.5 * (L + R), H - 16);
    svg_put_text(out, p->xlabel);
    fprintf(out, "</text>\n<text font-size=\"13\" text-anchor=\"middle\" "
                 "transform=\"translate(22,%.0f) rotate(-90)\">", 0.5 * (T + B));
    svg_put_text(out, p->ylabel);
    fprintf(out, "</text>\n");
}

/* Marker of series s: filled circles, then open squares (visible over the first series). */
static void marker(FILE *out, int s, double x, double y)
{
    if (s == 0)
        fprintf(out, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"3.2\" fill=\"%s\"/>\n", x, y,
                series_colour[s]);
    else
        fprintf(out, "<rect x=\"%.2f\" y=\"%.2f\" width=\"8\" height=\"8\" fill=\"none\" "
                     "stroke=\"%s\" stroke-width=\"1.4\"/>\n", x - 4, y - 4, series_colour[s]);
}

/* A value exactly 0 on a log axis: an open triangle pointing down, its tip on the axis. */
static void zero_marker(FILE *out, int s, double x, double y)
{
    fprintf(out, "<polygon class=\"zero\" fill=\"white\" stroke=\"%s\" stroke-width=\"1.4\" "
                 "points=\"%.2f,%.2f %.2f,%.2f %.2f,%.2f\"/>\n", series_colour[s], x, y, x - 5,
            y - 9, x + 5, y - 9);
}

static const char *dash[SVG_MAX_SERIES] = {"", " stroke-dasharray=\"6 3\""};

static void series(FILE *out, const svg_plot *p, const axes *a, int s)
{
    int i, open = 0;
    for (i = 0; i < p->series[s].n; i++) {
        if (!usable(p, s, i)) {
            if (open) fprintf(out, "\"/>\n");
            open = 0;
            continue;
        }
        if (!open)
            fprintf(out, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.6\"%s "
                         "stroke-linejoin=\"round\" points=\"", series_colour[s], dash[s]);
        open = 1;
        fprintf(out, "%.2f,%.2f ", px(a, p->series[s].x[i]), py(a, p->series[s].y[i]));
    }
    if (open) fprintf(out, "\"/>\n");
    for (i = 0; i < p->series[s].n; i++)
        if (usable(p, s, i)) marker(out, s, px(a, p->series[s].x[i]), py(a, p->series[s].y[i]));
    for (i = 0; i < p->series[s].n; i++)
        if (zero_on_log(p, s, i)) zero_marker(out, s, px(a, p->series[s].x[i]), B);
}

/* Over the plot, right-aligned: what the zero markers mean. */
static void zero_note(FILE *out, const svg_plot *p)
{
    const int n = zeros_on_log(p);
    if (!n) return;
    fprintf(out, "<g class=\"zero-note\">");
    zero_marker(out, 0, R - 6, T - 10);
    fprintf(out, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"11\" text-anchor=\"end\">"
                 "%d value%s exactly 0: drawn at the bottom of the log axis</text></g>\n",
            R - 14, T - 6, n, n == 1 ? "" : "s");
}

/* How many points fall in the box x0..x0+w, y0..y0+h (pixels). */
static int inside_box(double x, double y, double x0, double y0, double w, double h)
{
    return x >= x0 - 6 && x <= x0 + w + 6 && y >= y0 - 6 && y <= y0 + h + 6;
}

/* How much of the series a box at (x0, y0) would hide: its points, and 16 samples of each
 * line between two of them. */
static int covered(const svg_plot *p, const axes *a, double x0, double y0, double w, double h)
{
    int s, i, k, n = 0;
    for (s = 0; s < p->series_count; s++)
        for (i = 0; i < p->series[s].n; i++) {
            double x, y, xn, yn;
            if (!usable(p, s, i)) continue;
            x = px(a, p->series[s].x[i]), y = py(a, p->series[s].y[i]);
            n += 16 * inside_box(x, y, x0, y0, w, h);
            if (i + 1 == p->series[s].n || !usable(p, s, i + 1)) continue;
            xn = px(a, p->series[s].x[i + 1]), yn = py(a, p->series[s].y[i + 1]);
            for (k = 1; k < 16; k++)
                n += inside_box(x + (xn - x) * k / 16.0, y + (yn - y) * k / 16.0, x0, y0, w, h);
        }
    return n;
}

/* The legend in the corner of the box that covers the fewest points, on white. */
static void legend(FILE *out, const svg_plot *p, const axes *a)
{
    int s, n = 0, c, best = -1, fewest = 0;
    double width = 0, h, x0 = 0, y0 = 0;
    for (s = 0; s < p->series_count; s++)
        if (p->series[s].label) n++, width = fmax(width, 6.6 * (double)strlen(p->series[s].label));
    if (n == 0) return;
    width += 56, h = 8 + 18 * n;
    for (c = 0; c < 4; c++) { /* upper left, upper right, lower right, lower left */
        const double x = c == 0 || c == 3 ? L + 10 : R - 10 - width,
                     y = c < 2 ? T + 10 : B - 10 - h;
        const int k = covered(p, a, x, y, width, h);
        if (best < 0 || k < fewest) best = c, fewest = k, x0 = x, y0 = y;
    }
    fprintf(out, "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" fill=\"white\" "
                 "fill-opacity=\"0.9\" stroke=\"#999\"/>\n", x0, y0, width, h);
    for (s = 0, n = 0; s < p->series_count; s++) {
        const double y = y0 + 18 + 18 * n;
        if (!p->series[s].label) continue;
        fprintf(out, "<line x1=\"%.0f\" y1=\"%.0f\" x2=\"%.0f\" y2=\"%.0f\" stroke=\"%s\" "
                     "stroke-width=\"1.6\"%s/>\n", x0 + 8, y - 4, x0 + 36, y - 4,
                series_colour[s], dash[s]);
        marker(out, s, x0 + 22, y - 4);
        fprintf(out, "<text x=\"%.0f\" y=\"%.0f\" font-size=\"12\">", x0 + 46, y);
        svg_put_text(out, p->series[s].label);
        fprintf(out, "</text>\n");
        n++;
    }
}

void svg_plot_init(svg_plot *plot)
{
    memset(plot, 0, sizeof *plot);
    plot->series_count = 1;
    plot->y_from_zero = 1;
}

int svg_write_plot(const char *path, const svg_plot *p)
{
    axes a;
    FILE *out;
    int s;
    if (p->series_count < 1 || p->series_count > SVG_MAX_SERIES || !ranges(p, &a)) return -1;
    if (!(out = fopen(path, "w"))) return -1;
    svg_open(out, W, H);
    grid(out, &a);
    labels(out, p);
    for (s = 0; s < p->series_count; s++) series(out, p, &a, s);
    legend(out, p, &a);
    zero_note(out, p);
    fprintf(out, "</svg>\n");
    s = ferror(out);
    return fclose(out) == 0 && !s ? 0 : -1;
}

int svg_write_curve(const char *path, const char *title, const char *xlabel, const char *ylabel,
                    int n, const double *x, const double *y)
{
    svg_plot p;
    svg_plot_init(&p);
    p.title = title, p.xlabel = xlabel, p.ylabel = ylabel;
    p.series[0].n = n, p.series[0].x = x, p.series[0].y = y;
    return svg_write_plot(path, &p);
}
