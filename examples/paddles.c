/* The paper's validation set-up (its reference [1], issue 12): SOFA's liver2.obj (1170 vertices,
 * the material of examples/liver.c: Y = 30, gamma = 3, rho = 1, concave fibers culled, y up,
 * gravity 10 along -y) lying on a lower paddle and pressed by an upper one. No vertex is fixed
 * in y: the lower paddle alone holds the liver up (a body held by tools). Horizontally the
 * liver is held by one vertex fixed in x and z only (FIX_AXES): the vertex nearest the centre of
 * the bounding box (vertex 440, on the side at mid-height), which neither paddle reaches; its
 * reactions are horizontal only, so it carries none of the weight or the squeeze.
 *
 * Paddles: FBF_TOOL_PLANE fills z <= 0 of its frame. The lower one is turned -90 degrees about
 * x, quaternion (-sin 45, 0, 0, cos 45): its frame z is body +y, it fills y <= the lowest
 * vertex's height. The upper one is turned +90 degrees, (sin 45, 0, 0, cos 45): frame z is
 * body -y, it fills y >= its height. Gravity comes first: a tiny step (TINY, which puts the
 * bottom on the paddle: 2 vertices) and then GRAVITY_STEPS steps to 10; the liver settles on
 * the lower paddle (100 vertices, its top 0.22 lower). The upper paddle then starts GAP of the
 * height above the settled top and is lowered in STEPS steps of INCREMENTS increments by PRESS
 * of the rest height.
 *
 * Linear mode (the rest shape's matrix, kept for the whole run, so each contact vertex's three
 * columns of the response are solved once): nonlinear mode refactors every increment and solves
 * them again, some 4 s per increment here. With 2 increments per step the force at 30 % is
 * 13.4056 instead of 13.3846 (0.16 %).
 *
 * The program fails (exit 1) unless every step is physical: both paddle forces (y components:
 * the body pushes the lower paddle down, the upper one up) never decrease and the upper one grows
 * at every step it touches, no vertex is inside either paddle by more than 1e-9 of the height,
 * and |V/V0 - 1| <= 1e-10 (exact volume). It prints, and does not assert, lower - upper: the
 * net hydrostatic load the increments applied, against the weight rho g V0 of the rest shape.
 *
 * Usage: paddles [output folder, default out] [mesh, default ../shared/meshes/liver2.obj].
 * Writes there paddles_force.svg (the upper paddle's force against its displacement),
 * paddles.svg (rest and pressed, the paddles, the held vertex and the paddles' forces) and
 * paddles.obj (pressed liver). */
#include "example_def.h"
#include <fiberfluid.h>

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

#ifndef GRAVITY_STEPS
#define GRAVITY_STEPS 2 /* gravity reached in this many steps, after a tiny one */
#endif
#ifndef STEPS
#define STEPS 15        /* the upper paddle's steps */
#endif
#ifndef INCREMENTS
#define INCREMENTS 1    /* per step */
#endif
#define TINY 0.01        /* the first gravity step's acceleration */
#define GAP 0.01        /* the upper paddle starts this fraction of the height above the top */
#ifndef PRESS
#define PRESS 0.30      /* and is lowered by this fraction of the rest height below the top */
#endif
#ifndef MODE
#define MODE FBF_MODE_LINEAR
#endif
#define FIX_AXES (FBF_AXIS_X | FBF_AXIS_Z)

#ifndef VIEW
#define VIEW 0.3, -0.12, -1.0 /* from the side, a little above the lower paddle */
#endif
#define S45 0.70710678118654752
static const double lower_rotation[4] = {-S45, 0, 0, S45}; /* frame z = body +y: solid below */
static const double upper_rotation[4] = {S45, 0, 0, S45};  /* frame z = body -y: solid above */
static const double gravity = 10.0, density = 1.0;

typedef struct row {
    double displacement, upper, lower, volume_change, upper_area, fluid_pressure;
    int upper_active, lower_active, increments;
} row;

static double deepest = 0; /* the deepest vertex inside a paddle over the run */

static int fail_body(const char *what, fbf_body *body)
{
    fprintf(stderr, "%s: %s\n", what, body ? fbf_body_last_error(body) : "no body");
    return 1;
}

/* Lowest and highest y of the n points. */
static void y_range(int n, const double *xyz, double *lo, double *hi)
{
    int i;
    *lo = *hi = xyz[1];
    for (i = 0; i < n; i++) *lo = fmin(*lo, xyz[3 * i + 1]), *hi = fmax(*hi, xyz[3 * i + 1]);
}

/* One step; fills r and checks it against the last row (r[-1]) and the paddles at y_lo, y_hi. */
static int step(fbf_body *body, int n, int lower_id, int upper_id, double y_lo, double y_hi,
                double height, double V0, double *xyz, row *r, int check)
{
    fbf_tool_contact lc, uc;
    fbf_step_stats stats;
    double lo, hi;
    fbf_status st = fbf_body_step(body, INCREMENTS);
    if (st != FBF_OK) {
        fprintf(stderr, "step: %s: %s\n", fbf_status_string(st), fbf_body_last_error(body));
        return 1;
    }
    if (fbf_body_get_tool_contact(body, lower_id, &lc) != FBF_OK ||
        fbf_body_get_tool_contact(body, upper_id, &uc) != FBF_OK ||
        fbf_body_get_stats(body, &stats) != FBF_OK || fbf_body_get_positions(body, xyz) != FBF_OK)
        return fail_body("query", body);
    y_range(n, xyz, &lo, &hi);
    deepest = fmax(deepest, fmax(y_lo - lo, hi - y_hi));
    r->upper = uc.force[1];
    r->lower = -lc.force[1];
    r->upper_active = uc.active_vertices;
    r->lower_active = lc.active_vertices;
    r->upper_area = uc.area;
    r->fluid_pressure = fbf_body_pressure(body);
    r->volume_change = fbf_body_volume(body) / V0 - 1;
    r->increments = stats.increments;
    if (lo < y_lo - 1e-9 * height || hi > y_hi + 1e-9 * height ||
        !(fabs(r->volume_change) <= 1e-10) ||
        (check && (!(r->upper >= r[-1].upper) || !(r->lower >= r[-1].lower) ||
                   (r[-1].upper > 0 && !(r->upper > r[-1].upper))))) {
        fprintf(stderr, "not physical: upper force %.9g after %.9g, lower %.9g after %.9g, "
                "lowest vertex %g below the lower paddle, highest %g above the upper one, "
                "V/V0 - 1 = %g\n", r->upper, r[-1].upper, r->lower, r[-1].lower, y_lo - lo,
                hi - y_hi, r->volume_change);
        return 1;
    }
    return 0;
}

/* rest and pressed liver with the two paddles (planes) at their rest and final heights, the
 * held vertex, the contact forces, P and V/V0. */
static int write_picture(const char *path, fbf_body *body, const fbf_mesh *m,
                         const double *pressed, int fixed, double y_lo, double y_up0,
                         double y_up1)
{
    const int n = m->vertex_count;
    double *contact = malloc(sizeof *contact * 3 * (size_t)n);
    unsigned *marks = calloc((size_t)n, sizeof *marks);
    svg_tool paddle[2];
    svg_scene s;
    int k, status = -1;
    if (!contact || !marks || fbf_body_get_contact_forces(body, contact) != FBF_OK) goto done;
    marks[fixed] = FIX_AXES;
    memset(paddle, 0, sizeof paddle);
    for (k = 0; k < 2; k++) {
        paddle[k].shape = SVG_TOOL_PLANE;
        paddle[k].normal[1] = k ? -1 : 1; /* out of the solid, toward the liver */
        paddle[k].rest_center[1] = k ? y_up0 : y_lo;
        paddle[k].center[1] = k ? y_up1 : y_lo;
    }
    svg_scene_init(&s);
    s.title = "fiberfluid: liver2 on a paddle under gravity, pressed by another lowered by "
              "30 % of its height";
    s.deformed_label = "pressed";
    s.vertex_count = n, s.rest = m->positions, s.deformed = pressed;
    s.triangle_count = m->triangle_count, s.triangles = m->triangles;
    {
        const double view[3] = {VIEW};
        for (k = 0; k < 3; k++) s.view[k] = view[k], s.up[k] = k == 1;
    }
    s.fixed = marks;
    s.arrows[1].vectors = contact, s.arrows[1].label = "paddle force on the liver";
    s.arrows[1].to_vertex = 1;
    s.tool_count = 2, s.tools = paddle;
    s.pressure = fbf_body_pressure(body);
    s.volume_ratio = fbf_body_volume(body) / fbf_body_rest_volume(body);
    status = svg_write_scene(path, &s);
done:
    free(contact);
    free(marks);
    return status;
}

static int run(const char *dir, const fbf_mesh *m)
{
    fbf_body_def def = example_def(m, 30.0, 3.0, density);
    fbf_tool_def lower = fbf_default_tool_def(), upper = fbf_default_tool_def();
    fbf_body *body = NULL;
    const int n = m->vertex_count;
    double *xyz = malloc(sizeof *xyz * 3 * (size_t)n), lo, hi, height, V0, top, start, y_hi,
           travel[STEPS + 1], force[STEPS + 1], c[3] = {0, 0, 0}, best = INFINITY;
    row rows[GRAVITY_STEPS + STEPS + 2], *r;
    char error[256], path[1024];
    fbf_mesh out = *m;
    int lower_id, upper_id, k, i, fixed = -1, status = 1;
    if (!xyz) goto done;
    {   /* the vertex nearest the bounding box's centre (mid-height, on the side): the hold */
        double blo[3], bhi[3];
        for (k = 0; k < 3; k++) blo[k] = bhi[k] = m->positions[k];
        for (i = 0; i < n; i++)
            for (k = 0; k < 3; k++)
                blo[k] = fmin(blo[k], m->positions[3 * i + k]),
                bhi[k] = fmax(bhi[k], m->positions[3 * i + k]);
        for (k = 0; k < 3; k++) c[k] = 0.5 * (blo[k] + bhi[k]);
        for (i = 0; i < n; i++) {
            const double *p = m->positions + 3 * i;
            const double d = pow(p[0] - c[0], 2) + pow(p[1] - c[1], 2) + pow(p[2] - c[2], 2);
            if (d < best) best = d, fixed = i;
        }
    }
    def.cull_concave = 1;
    def.mode = MODE;
    if (fbf_body_create_ex(&def, &body, error, sizeof error) != FBF_OK) {
        fprintf(stderr, "create: %s\n", error);
        goto done;
    }
    y_range(n, m->positions, &lo, &hi);
    height = hi - lo;
    V0 = fbf_body_rest_volume(body);
    if (fbf_body_fix(body, fixed, FIX_AXES) != FBF_OK) {
        fail_body("fix", body);
        goto done;
    }
    lower.shape = upper.shape = FBF_TOOL_PLANE;
    memcpy(lower.rotation, lower_rotation, sizeof lower.rotation);
    memcpy(upper.rotation, upper_rotation, sizeof upper.rotation);
    lower.position[1] = lo;
    upper.position[1] = hi + 10 * height; /* out of the way while the liver settles */
    if (fbf_body_add_tool(body, &lower, &lower_id) != FBF_OK ||
        fbf_body_add_tool(body, &upper, &upper_id) != FBF_OK) {
        fail_body("add tool", body);
        goto done;
    }
    printf("liver2: %d vertices, height %.4f (y %.4f .. %.4f), V0 %.6f, weight rho g V0 %.6f; "
           "Y 30, gamma 3, rho 1, g 10, concave fibers culled (%lld kept); %s mode; vertex %d "
           "fixed in x and z; gravity in %d steps, then the upper paddle in %d steps of %d "
           "increments to %.0f %% of the height\n", n, height, lo, hi, V0, density * gravity * V0,
           fbf_body_fiber_count(body), MODE == FBF_MODE_LINEAR ? "linear" : "nonlinear", fixed,
           GRAVITY_STEPS, STEPS, INCREMENTS, 100 * PRESS);
    memset(rows, 0, sizeof rows);
    for (k = 0; k <= GRAVITY_STEPS; k++) { /* k = 0: a tiny first step puts the bottom down */
        const double a[3] = {0, k ? -gravity * k / GRAVITY_STEPS : -TINY, 0};
        r = rows + k + 1;
        if (fbf_body_set_acceleration(body, a) != FBF_OK) {
            fail_body("gravity", body);
            goto done;
        }
        if (step(body, n, lower_id, upper_id, lo, upper.position[1], height, V0, xyz, r, 1))
            goto done;
        printf("gravity %4.1f: lower paddle %.6f (%d vertices), V/V0 - 1 = %.1e, %d increments\n",
               -a[1], r->lower, r->lower_active, r->volume_change, r->increments);
    }
    {
        double bottom;
        y_range(n, xyz, &bottom, &top);
    }
    start = top + GAP * height;
    printf("settled: top %.4f (sagged %.4f); upper paddle from %.4f\n", top, hi - top, start);
    printf("%4s %10s %12s %12s %6s %6s %12s %10s %11s %5s\n", "step", "paddle d", "upper F",
           "lower F", "up n", "low n", "lower-upper", "fluid P", "V/V0 - 1", "incr");
    travel[0] = 0, force[0] = 0;
    for (k = 1; k <= STEPS; k++) {
        const double d = (start - top) + PRESS * height * k / STEPS;
        double at[3] = {0, 0, 0};
        at[1] = y_hi = start - d;
        r = rows + GRAVITY_STEPS + 1 + k;
        if (fbf_body_set_tool_pose(body, upper_id, at, upper_rotation) != FBF_OK) {
            fail_body("pose", body);
            goto done;
        }
        if (step(body, n, lower_id, upper_id, lo, y_hi, height, V0, xyz, r, 1)) {
            fprintf(stderr, "at step %d (paddle displacement %.4f)\n", k, d);
            goto done;
        }
        r->displacement = d;
        travel[k] = d, force[k] = r->upper;
        printf("%4d %10.4f %12.6f %12.6f %6d %6d %12.6f %10.4f %11.1e %5d\n", k, d, r->upper,
               r->lower, r->upper_active, r->lower_active, r->lower - r->upper,
               r->fluid_pressure, r->volume_change, r->increments);
    }
    r = rows + GRAVITY_STEPS + 1 + STEPS;
    printf("at %.0f %% (paddle down %.4f, gap %.4f): upper %.6f, lower %.6f, lower - upper %.6f "
           "= %.6f of the weight %.6f; deepest vertex inside a paddle %.2g\n", 100 * PRESS,
           travel[STEPS], y_hi - lo, r->upper, r->lower, r->lower - r->upper,
           (r->lower - r->upper) / (density * gravity * V0), density * gravity * V0, deepest);
    make_folder(dir);
    snprintf(path, sizeof path, "%s/paddles_force.svg", dir);
    if (svg_write_curve(path, "fiberfluid: liver2 between two paddles, upper paddle force",
                        "upper paddle displacement (from just above the settled liver)",
                        "upper paddle force", STEPS + 1, travel, force) != 0)
        goto io;
    snprintf(path, sizeof path, "%s/paddles.svg", dir);
    if (write_picture(path, body, m, xyz, fixed, lo, hi + GAP * height, y_hi) != 0) goto io;
    out.positions = xyz;
    snprintf(path, sizeof path, "%s/paddles.obj", dir);
    if (fbf_mesh_save_obj(path, &out) != FBF_OK) goto io;
    printf("wrote %s/paddles_force.svg, paddles.svg, paddles.obj\n", dir);
    status = 0;
    goto done;
io:
    fprintf(stderr, "cannot write %s (does the folder exist?)\n", path);
done:
    fbf_body_destroy(body);
    free(xyz);
    return status;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "out";
    const char *file = argc > 2 ? argv[2] : "../shared/meshes/liver2.obj";
    char error[256];
    fbf_mesh m;
    int status;
    if (fbf_mesh_load_obj(file, NULL, &m, error, sizeof error) != FBF_OK) {
        fprintf(stderr, "%s: %s\n", file, error);
        return 1;
    }
    status = run(dir, &m);
    fbf_mesh_free(&m);
    return status;
}
