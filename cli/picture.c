/* The run's pictures through examples/common/svg.h: rest and deformed with the fixed vertices,
 * the forces and the tools; P, the volume error and the tools' forces per step. */
#include "cli.h"

#include "svg.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void svg_tool_of(const cli_tool *t, int steps, svg_tool *out)
{
    double q[4];
    memset(out, 0, sizeof *out);
    out->shape = t->shape == FBF_TOOL_PLANE ? SVG_TOOL_PLANE
               : t->shape == FBF_TOOL_BOX ? SVG_TOOL_BOX : SVG_TOOL_SPHERE;
    cli_tool_pose(t, 0, steps, out->rest_center, q);
    cli_tool_pose(t, steps, steps, out->center, out->rotation);
    memcpy(out->normal, t->normal, sizeof out->normal);
    memcpy(out->half, t->half, sizeof out->half);
    out->radius = t->radius;
}

/* The camera's up: the --up axis. */
static void up_vector(int axis, double up[3])
{
    up[0] = up[1] = up[2] = 0;
    up[axis] = 1;
}

int cli_write_picture(const cli_picture *p)
{
    const cli_run_options *o = p->o;
    svg_tool tools[CLI_MAX_ITEMS];
    char deformed[128];
    svg_scene s;
    int t;
    svg_scene_init(&s);
    for (t = 0; t < o->tool_count; t++) svg_tool_of(o->tools + t, o->steps, tools + t);
    snprintf(deformed, sizeof deformed, "deformed (step %d)", o->steps);
    s.title = p->title, s.note = p->note, s.length_unit = o->length_unit;
    s.deformed_label = deformed;
    s.vertex_count = p->vertex_count, s.rest = p->rest, s.deformed = p->deformed;
    s.triangle_count = p->triangle_count, s.triangles = p->triangles;
    memcpy(s.view, o->view, sizeof s.view);
    up_vector(o->up_axis, s.up);
    s.fixed = p->fixed;
    s.arrows[0].vectors = p->applied, s.arrows[0].label = "applied force";
    s.arrows[1].vectors = p->contact, s.arrows[1].label = "contact force";
    s.arrows[0].unit = s.arrows[1].unit = o->force_unit;
    s.arrows[1].to_vertex = 1;
    s.tool_count = o->tool_count, s.tools = tools;
    s.pressure = p->pressure, s.pressure_unit = o->pressure_unit;
    s.volume_ratio = p->volume_ratio;
    return svg_write_scene(p->path, &s);
}

/* ---- plots ----------------------------------------------------------------------------------- */

static char *label(char *buf, size_t size, const char *what, const char *unit)
{
    if (unit) snprintf(buf, size, "%s (%s)", what, unit);
    else snprintf(buf, size, "%s", what);
    return buf;
}

/* Two opposed planes (normals within 1 degree of opposite): their distance per step. */
static int thickness(const cli_run_options *o, int steps, double *out)
{
    const cli_tool *a = o->tools, *b = o->tools + 1;
    double na, nb, c;
    int s, k;
    if (o->tool_count != 2 || a->shape != FBF_TOOL_PLANE || b->shape != FBF_TOOL_PLANE) return 0;
    na = sqrt(a->normal[0] * a->normal[0] + a->normal[1] * a->normal[1] +
              a->normal[2] * a->normal[2]);
    nb = sqrt(b->normal[0] * b->normal[0] + b->normal[1] * b->normal[1] +
              b->normal[2] * b->normal[2]);
    c = (a->normal[0] * b->normal[0] + a->normal[1] * b->normal[1] + a->normal[2] * b->normal[2]) /
        (na * nb);
    if (c > -0.99985) return 0;
    for (s = 0; s <= steps; s++) {
        double pa[3], pb[3], q[4], d = 0;
        cli_tool_pose(a, s, steps, pa, q);
        cli_tool_pose(b, s, steps, pb, q);
        for (k = 0; k < 3; k++) d += (pb[k] - pa[k]) * a->normal[k] / na;
        out[s] = d;
    }
    return 1;
}

static int all_planes(const cli_run_options *o)
{
    int t;
    for (t = 0; t < o->tool_count; t++)
        if (o->tools[t].shape != FBF_TOOL_PLANE) return 0;
    return 1;
}

/* "tool 0: plane, normal (0, 0, 1)", "tool 1: sphere, r = 0.2" */
static void tool_name(const cli_tool *t, int id, char *buf, size_t size)
{
    if (t->shape == FBF_TOOL_PLANE)
        snprintf(buf, size, "tool %d: plane, normal (%g, %g, %g)", id, t->normal[0], t->normal[1],
                 t->normal[2]);
    else if (t->shape == FBF_TOOL_SPHERE)
        snprintf(buf, size, "tool %d: sphere, radius %g", id, t->radius);
    else
        snprintf(buf, size, "tool %d: box %g x %g x %g", id, 2 * t->half[0], 2 * t->half[1],
                 2 * t->half[2]);
}

static int force_plot(const char *path, const cli_run_options *o, const cli_history *h,
                      const double *x, int by_thickness)
{
    double *y = malloc(sizeof *y * (size_t)(h->steps + 1) * SVG_MAX_SERIES);
    char names[SVG_MAX_SERIES][128], xl[160], yl[160];
    svg_plot p;
    int t, s, rc;
    if (!y) return -1;
    svg_plot_init(&p);
    p.title = by_thickness ? "compression: plate force against thickness"
                           : "tool forces per load step";
    p.xlabel = by_thickness ? label(xl, sizeof xl, "thickness (distance between the two plates)",
                                    o->length_unit ? o->length_unit : "model units")
                            : "load step";
    p.ylabel = label(yl, sizeof yl, all_planes(o) ? "force on the plane, along its normal"
                                                   : "force on the tool (planes: normal part)",
                     o->force_unit ? o->force_unit : "model units");
    p.series_count = h->tool_count < SVG_MAX_SERIES ? h->tool_count : SVG_MAX_SERIES;
    for (t = 0; t < p.series_count; t++) {
        double *yt = y + (size_t)t * (size_t)(h->steps + 1);
        for (s = 0; s <= h->steps; s++) yt[s] = h->tool_force[s * h->tool_count + t];
        tool_name(o->tools + t, t, names[t], sizeof names[t]);
        p.series[t].n = h->steps + 1, p.series[t].x = x, p.series[t].y = yt;
        p.series[t].label = names[t];
    }
    rc = svg_write_plot(path, &p);
    free(y);
    return rc;
}

/* path = base + suffix, whole (CLI_PATH bytes); -1 when it does not fit. */
static int plot_path(char *path, const char *base, const char *suffix)
{
    const int n = snprintf(path, CLI_PATH, "%s%s", base, suffix);
    return n >= 0 && n < CLI_PATH ? 0 : (errno = ENAMETOOLONG, -1);
}

int cli_write_plots(const char *base, const cli_run_options *o, const cli_history *h,
                    void (*wrote)(const char *path, void *user), void *user)
{
    const size_t n = (size_t)h->steps + 1;
    double *x = malloc(sizeof *x * n), *err = malloc(sizeof *err * n),
           *gap = malloc(sizeof *gap * n);
    char path[CLI_PATH], yl[160];
    svg_plot p;
    int s, rc = -1, by_thickness;
    if (!x || !err || !gap) goto done;
    for (s = 0; s <= h->steps; s++) x[s] = s, err[s] = fabs(h->volume_error[s]);
    svg_plot_init(&p);
    p.title = "fluid pressure per load step", p.xlabel = "load step";
    p.ylabel = label(yl, sizeof yl, "fluid pressure P",
                     o->pressure_unit ? o->pressure_unit : "model units");
    p.series[0].n = (int)n, p.series[0].x = x, p.series[0].y = h->pressure;
    if (plot_path(path, base, "_pressure.svg")) goto done;
    if (svg_write_plot(path, &p)) goto done;
    wrote(path, user);
    p.title = "incompressibility: volume error per load step";
    p.ylabel = "|V/V0 - 1|", p.log_y = 1, p.series[0].y = err;
    if (plot_path(path, base, "_volume.svg")) goto done;
    if (svg_write_plot(path, &p)) goto done; /* errors exactly 0 drawn at the axis, noted */
    wrote(path, user);
    if (h->tool_count > 0) {
        by_thickness = thickness(o, h->steps, gap);
        if (plot_path(path, base, "_force.svg")) goto done;
        if (force_plot(path, o, h, by_thickness ? gap : x, by_thickness)) goto done;
        wrote(path, user);
    }
    rc = 0;
done:
    free(x), free(err), free(gap);
    return rc;
}
