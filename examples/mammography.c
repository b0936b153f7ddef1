/* Mammographic compression (issue 12): the dome of the breast study (examples/breast.c, 200
 * vertices, radius and height 7 cm) on the chest wall, its flat base z = 0 fixed in all axes, is
 * pressed toward the wall by a paddle: a rigid plane parallel to the wall that moves along the
 * wall's normal, as the paper's load does. The paddle is FBF_TOOL_PLANE (solid where z <= 0 of
 * its frame) turned 180 degrees about x, quaternion (1, 0, 0, 0): at position (0, 0, h) it fills
 * z >= h. It starts 1 % of the height above the apex and is lowered in 20 steps of 4 increments
 * (fbf_body_set_tool_pose + fbf_body_step) to 50 % of the height, 2.5 % per step.
 *
 * Material: breast_default_params(), Y = 800 Pa, gamma = 0, rho = 1000 kg/m^3, SI units, and no
 * gravity (acceleration 0, so rho does nothing). gamma = 0 is kept: no step folds or diverges (a
 * surface tension is not needed), and the checks below hold. Nonlinear mode (the matrix of the
 * current shape every increment): 50 % is a large deformation. The force at 50 % converges with
 * the increments: 4.3185 N with 1 per step, 4.3191 with 4, 4.3192 with 16. Linear mode (the rest
 * shape's matrix, the breast study's) gives 3.7625 N at 50 % for any number of increments, and is
 * printed for comparison; pressed on to 90 % it spreads the contact over 0.34 m^2, eleven times
 * the rest dome's curved surface (0.030 m^2; nonlinear mode: 0.064 m^2), because its fibers do
 * not turn with the tissue.
 *
 * The program fails (exit 1) unless every step is physical: the paddle force (its z component,
 * positive: the body pushes the paddle up) grows at every step, no vertex is above the paddle by
 * more than 1e-9 of the height, |V/V0 - 1| <= 1e-10 (exact volume), and the chest wall holds
 * the paddle's force (the z reactions of the base, fbf_body_get_reactions, sum to -force to 1e-9;
 * measured: within 1e-14 N).
 *
 * Fixed vertices win over tools: a vertex fixed in any axis is never a contact. Here the paddle
 * stays 35 mm from the chest wall and never meets one; a paddle lowered onto the wall, or two
 * paddles closing across the dome (the fixed rim is in their way long before 50 %), leave the
 * fixed vertices where their fixes hold them, inside the tool, and the step succeeds:
 * fbf_body_get_tool_contact counts only the free vertices it pushes (their forces and areas).
 *
 * Usage: mammography [output folder, default out]. Writes there mammography_force.svg (the
 * force-thickness curves of both modes), mammography.svg (rest and compressed) and mammography.obj
 * (compressed). */
#include "example_def.h"
#include <fiberfluid.h>

#include "breast_study.h"
#include "svg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(__unix__) || defined(__APPLE__)
#include <sys/stat.h>
#define make_folder(path) mkdir(path, 0777)
#else
#define make_folder(path) ((void)(path))
#endif

#define STEPS 20      /* to 50 % of the height, 2.5 % each */
#define INCREMENTS 4  /* per step */
#define GAP 0.01      /* the paddle starts this fraction of the height above the apex */

typedef struct row {
    double thickness, force, area, mean_pressure, fluid_pressure, volume_change;
    int active, increments;
} row;

static const double paddle_rotation[4] = {1, 0, 0, 0}; /* 180 degrees about x: solid z >= h */

static fbf_status make_body(const breast_params *prm, const fbf_mesh *m, fbf_mode mode,
                            fbf_body **out)
{
    fbf_body_def def = example_def(m, prm->young, prm->surface_tension, prm->density);
    char error[256];
    fbf_status st;
    int i;
    def.mode = mode;
    if ((st = fbf_body_create_ex(&def, out, error, sizeof error)) != FBF_OK) {
        fprintf(stderr, "create: %s\n", error);
        return st;
    }
    for (i = 0; i < m->vertex_count; i++) /* the chest wall */
        if (m->positions[3 * i + 2] == 0.0 && (st = fbf_body_fix(*out, i, FBF_AXIS_ALL)) != FBF_OK)
            return st;
    return FBF_OK;
}

/* Lowers the paddle step by step; rows[0] is the start, rows[k] after step k. xyz receives the
 * final shape. Fails on a step that fails or is not physical. */
static int press(const breast_params *prm, const fbf_mesh *m, fbf_mode mode, row *rows,
                 double *xyz)
{
    fbf_tool_def paddle = fbf_default_tool_def();
    fbf_body *body = NULL;
    double V0, *reactions = malloc(3 * sizeof(double) * (size_t)m->vertex_count);
    int id, k, i, bad = 1;
    if (!reactions || make_body(prm, m, mode, &body) != FBF_OK) goto done;
    paddle.shape = FBF_TOOL_PLANE;
    memcpy(paddle.rotation, paddle_rotation, sizeof paddle.rotation);
    paddle.position[2] = prm->height * (1 + GAP);
    if (fbf_body_add_tool(body, &paddle, &id) != FBF_OK) goto fail;
    V0 = fbf_body_rest_volume(body);
    memset(rows, 0, sizeof *rows);
    rows[0].thickness = paddle.position[2];
    for (k = 1; k <= STEPS; k++) {
        const double h = prm->height * (1 - 0.5 * k / STEPS), at[3] = {0, 0, h};
        fbf_tool_contact c;
        fbf_step_stats stats;
        double top = 0, wall = 0;
        row *r = rows + k;
        if (fbf_body_set_tool_pose(body, id, at, paddle_rotation) != FBF_OK ||
            fbf_body_step(body, INCREMENTS) != FBF_OK ||
            fbf_body_get_tool_contact(body, id, &c) != FBF_OK ||
            fbf_body_get_stats(body, &stats) != FBF_OK ||
            fbf_body_get_positions(body, xyz) != FBF_OK ||
            fbf_body_get_reactions(body, reactions) != FBF_OK)
            goto fail;
        for (i = 0; i < m->vertex_count; i++)
            top = fmax(top, xyz[3 * i + 2]), wall += reactions[3 * i + 2];
        r->thickness = h;
        r->force = c.force[2];
        r->area = c.area;
        r->mean_pressure = c.mean_pressure;
        r->fluid_pressure = fbf_body_pressure(body);
        r->volume_change = fbf_body_volume(body) / V0 - 1;
        r->active = c.active_vertices;
        r->increments = stats.increments;
        if (!(r->force > r[-1].force) || top > h + 1e-9 * prm->height ||
            !(fabs(r->volume_change) <= 1e-10) || !(fabs(wall + r->force) <= 1e-9 * r->force)) {
            fprintf(stderr, "step %d is not physical: force %g N after %g N, top vertex %g m "
                    "above the paddle, V/V0 - 1 = %g, chest wall %g N\n", k, r->force,
                    r[-1].force, top - h, r->volume_change, wall);
            goto done;
        }
    }
    bad = 0;
    goto done;
fail:
    fprintf(stderr, "%s\n", body ? fbf_body_last_error(body) : "no body");
done:
    fbf_body_destroy(body);
    free(reactions);
    return bad;
}

/* Rest and compressed, the chest wall's fixed vertices marked, the paddle at its first and last
 * heights, P and V/V0 of the last step; lengths in m. */
static int write_picture(const char *path, const fbf_mesh *m, const row *rows,
                         const double *compressed, const double view[3], const double up[3])
{
    unsigned *wall = calloc((size_t)m->vertex_count, sizeof *wall);
    svg_tool paddle;
    svg_scene s;
    int i, rc;
    if (!wall) return -1;
    for (i = 0; i < m->vertex_count; i++)
        wall[i] = m->positions[3 * i + 2] == 0.0 ? FBF_AXIS_ALL : 0;
    memset(&paddle, 0, sizeof paddle);
    paddle.shape = SVG_TOOL_PLANE;
    paddle.normal[2] = -1; /* solid above, toward the breast below */
    paddle.rest_center[2] = rows[0].thickness, paddle.center[2] = rows[STEPS].thickness;
    svg_scene_init(&s);
    s.title = "fiberfluid: breast compressed by a paddle to 50 % of its height";
    s.length_unit = "m", s.pressure_unit = "Pa", s.deformed_label = "compressed (nonlinear)";
    s.vertex_count = m->vertex_count, s.rest = m->positions, s.deformed = compressed;
    s.triangle_count = m->triangle_count, s.triangles = m->triangles;
    memcpy(s.view, view, sizeof s.view);
    memcpy(s.up, up, sizeof s.up);
    s.fixed = wall;
    s.tool_count = 1, s.tools = &paddle;
    s.pressure = rows[STEPS].fluid_pressure, s.volume_ratio = 1 + rows[STEPS].volume_change;
    rc = svg_write_scene(path, &s);
    free(wall);
    return rc;
}

/* The force-thickness curves of both modes. */
static int write_force(const char *path, const row *rows, const row *linear)
{
    double thickness[STEPS + 1], force[STEPS + 1], force_linear[STEPS + 1];
    svg_plot p;
    int k;
    for (k = 0; k <= STEPS; k++)
        thickness[k] = 1000 * rows[k].thickness, force[k] = rows[k].force,
        force_linear[k] = linear[k].force;
    svg_plot_init(&p);
    p.title = "fiberfluid: paddle force against breast thickness";
    p.xlabel = "thickness: paddle height above the chest wall (mm)";
    p.ylabel = "paddle force (N)";
    p.series_count = 2;
    p.series[0].n = p.series[1].n = STEPS + 1;
    p.series[0].x = p.series[1].x = thickness;
    p.series[0].y = force, p.series[0].label = "nonlinear (current shape's matrix)";
    p.series[1].y = force_linear, p.series[1].label = "linear (rest shape's matrix)";
    return svg_write_plot(path, &p);
}

static int write_outputs(const char *dir, const fbf_mesh *m, const row *rows,
                         const row *linear, const double *compressed)
{
    const double view[3] = {1, 2, -0.6}, up[3] = {0, 0, 1};
    fbf_mesh out = *m;
    char path[1024];
    make_folder(dir);
    snprintf(path, sizeof path, "%s/mammography_force.svg", dir);
    if (write_force(path, rows, linear) != 0) goto fail;
    snprintf(path, sizeof path, "%s/mammography.svg", dir);
    if (write_picture(path, m, rows, compressed, view, up) != 0) goto fail;
    out.positions = (double *)compressed;
    snprintf(path, sizeof path, "%s/mammography.obj", dir);
    if (fbf_mesh_save_obj(path, &out) != FBF_OK) goto fail;
    printf("wrote %s/mammography_force.svg, mammography.svg, mammography.obj\n", dir);
    return 0;
fail:
    fprintf(stderr, "cannot write %s (does the folder exist?)\n", path);
    return 1;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "out";
    const breast_params prm = breast_default_params();
    row rows[STEPS + 1], linear[STEPS + 1];
    double *compressed = NULL;
    fbf_mesh m;
    int k, status = 1;
    if (fbf_mesh_dome(prm.segments, prm.rings, prm.radius, prm.height, NULL, &m) != FBF_OK)
        return 1;
    if (!(compressed = malloc(3 * sizeof(double) * (size_t)m.vertex_count))) goto done;
    printf("dome %d x %d (%d vertices): radius %g m, height %g m, Y %g Pa, gamma %g N/m, no "
           "gravity; nonlinear mode; paddle from %g m in %d steps of %d increments\n",
           prm.segments, prm.rings, m.vertex_count, prm.radius, prm.height, prm.young,
           prm.surface_tension, prm.height * (1 + GAP), STEPS, INCREMENTS);
    if (press(&prm, &m, FBF_MODE_LINEAR, linear, compressed) ||
        press(&prm, &m, FBF_MODE_NONLINEAR, rows, compressed))
        goto done;
    printf("%4s %10s %8s %10s %6s %10s %10s %10s %11s %5s\n", "step", "paddle mm", "compr %",
           "force N", "active", "area cm^2", "mean p Pa", "fluid P Pa", "V/V0 - 1", "incr");
    for (k = 0; k <= STEPS; k++) {
        const row *r = rows + k;
        printf("%4d %10.2f %8.1f %10.5f %6d %10.2f %10.2f %10.2f %11.1e %5d\n", k,
               1000 * r->thickness, 100 * (1 - r->thickness / prm.height), r->force, r->active,
               1e4 * r->area, r->mean_pressure, r->fluid_pressure, r->volume_change,
               r->increments);
    }
    printf("linear mode (the rest shape's matrix): %.5f N at 25 %%, %.5f N at 50 %%\n",
           linear[STEPS / 2].force, linear[STEPS].force);
    status = write_outputs(dir, &m, rows, linear, compressed);
done:
    free(compressed);
    fbf_mesh_free(&m);
    return status;
}
