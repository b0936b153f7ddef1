/* Mammographic compression in the craniocaudal (CC) view (issue 21, item 5), as the clinic does
 * it: the breast, a dome on the chest wall, is squeezed between two paddles that are
 * perpendicular to the chest wall, one above it and one below, and close toward each other
 * along a direction parallel to the wall, to a paddle separation of 50 mm.
 *
 * Geometry. The chest wall is the dome's base plane z = 0 (fbf_mesh_dome), fixed in all axes;
 * the breast points along +z, the patient's head is +y. The dome is a half-spheroid of base
 * radius a and height (projection) h = 0.8 a, volume V = 2/3 pi a^2 h, for V = 500 ml and
 * 800 ml. h/a = 0.8 is an assumption (a breast projects less far than a hemisphere, h/a = 1,
 * and a pendulous one further than a flat one); it is not a measurement. 36 segments by 12
 * rings: 830 vertices (the paper's 200-vertex dome gives a kinked force curve: the contact grows
 * by whole rings). The paddles are FBF_TOOL_PLANE turned -/+90 degrees about x (quaternions
 * (-/+0.7071, 0, 0, 0.7071)): the lower one solid where y <= -d/2, the upper one where
 * y >= d/2. They start 1 % of a outside the dome (|y| = 1.01 a) and close symmetrically about the
 * dome's centre to d = 50 mm in 20 steps of one increment. (In the clinic the lower paddle, the
 * detector, stays and the upper one comes down; with the chest wall fixed the symmetric closing
 * is the simpler set-up of the same squeeze.)
 *
 * Units (fiberfluid.h): m, kN, kPa and t/m^3; printed in N, mm, cm^2 and kPa.
 * Material: E = 3.25 kPa, the mean of fat (3.25 +- 0.91 kPa) and fibroglandular tissue
 * (3.24 +- 0.61 kPa) of Samani, Zubovits and Plewes, Phys. Med. Biol. 52 (2007) 1565-1576.
 * - the elastic model (FBF_MODEL_ELASTIC, E, nu = 0.5): linear elasticity, linear mode;
 * - the fiber model with Y = E. The fiber model's Y is not E: a Y that reproduces an FEM
 *   is 1.4-9.2 times its E depending on the case (docs/validation.md), and no calibration
 *   exists for this one, so the fiber numbers are not a prediction. Linear mode as well (same assumptions),
 *   gamma = 0.
 * Gravity is left out. The patient stands and the breast rests on the lower paddle, whose
 * weight (rho g V: 4.9 N at 500 ml, 7.8 N at 800 ml) the lower paddle and the chest wall carry;
 * with it (g = 9.81 m/s^2 toward -y, 1 t/m^3), the linear fiber model turns a triangle on the
 * lower side inside out at the last step (61 % compression, 20 or 40 steps alike): its sag and
 * the squeeze add up beyond what a model of the rest shape's stiffness can carry. Without it
 * both paddles carry the same force (a check of the symmetry).
 *
 * What is printed per model and volume: the upper (compression) paddle's force, its contact
 * area (fbf_tool_contact.area, the sum of the vertex areas |S_i| of the vertices it pushes) and
 * the mean contact pressure force / area, beside the clinical figures of Sullivan, Beam, Goodman
 * and Watt, "Measurement of force applied during mammography", Radiology 181 (1991) 355-357:
 * median compression force 122.5 N at a median compressed thickness of 46.5 mm; of the paddle
 * force about 22 % acts on the breast itself (~27 N), ~2.3 kPa mean pressure (issue 21).
 *
 * The chest wall: its fixed vertices with |y| > d/2 end up inside the paddles. A vertex
 * fixed in all axes cannot be pushed (the step counts it in tool_blocked_vertices), so the
 * paddles pass through the fixed wall, which stays where its fixes hold it; in the clinic the paddles' edges press on the
 * chest wall there. The program counts those vertices and reports them; the paddle force counts
 * only the free vertices it pushes.
 *
 * The program fails (exit 1) unless every step is physical: the upper paddle's force never
 * drops, no free vertex is beyond a paddle by more than 1e-9 a, and |V/V0 - 1| <= 1e-9. A model
 * the library refuses (the elastic one in a build without it) is reported and skipped.
 *
 * Usage: mammography [output folder, default out]. Writes mammography_force.svg (force against
 * separation, fiber model, both volumes), mammography_force_elastic.svg (the elastic model's,
 * when it ran), mammography.svg (the 500 ml dome at rest and compressed, the first model that
 * ran) and mammography.obj (that compressed shape). */
#include "example_def.h"
#include <fiberfluid.h>

#include "svg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(__unix__) || defined(__APPLE__)
#include <sys/stat.h>
#define make_folder(path) mkdir(path, 0777)
#else
#define make_folder(path) ((void)(path))
#endif

#define PI 3.14159265358979323846
#define SEGMENTS 36
#define RINGS 12            /* 36 * 23 + 2 = 830 vertices */
#define ASPECT 0.8          /* h / a */
#define SEPARATION 0.050    /* m: the paddles' final distance */
#define STEPS 20
#define GAP 0.01            /* the paddles start at |y| = (1 + GAP) a */
#define MODULUS 3.25        /* kPa (Samani et al. 2007) */
#define DENSITY 1.0         /* t/m^3 (no gravity: it does nothing) */
#define CLINIC_FORCE 122.5  /* N, median (Sullivan et al. 1991) */
#define CLINIC_THICKNESS 46.5 /* mm, median */
#define CLINIC_BREAST_SHARE 0.22 /* of the paddle force on the breast itself (issue 21) */
#define CLINIC_PRESSURE 2.3 /* kPa, mean (issue 21) */

enum { UPPER, LOWER };
static const fbf_model models[2] = {FBF_MODEL_ELASTIC, FBF_MODEL_FIBERS};
static const char *const model_names[2] = {"elastic", "fibers"};
static const double volumes[2] = {500e-6, 800e-6}; /* m^3 */

typedef struct result {
    double radius, height, separation[STEPS + 1], force[STEPS + 1]; /* N, upper paddle */
    double lower_force, area, mean_pressure, volume_change, seconds;
    int active, fixed_inside, ran;
} result;

/* The paddle at y = s * half (s = +1 upper, -1 lower), solid beyond it. */
static void paddle_pose(int s, double half, double position[3], double rotation[4])
{
    position[0] = position[2] = 0, position[1] = s * half;
    rotation[0] = s * sqrt(0.5), rotation[1] = rotation[2] = 0, rotation[3] = sqrt(0.5);
}

static fbf_status make_body(const fbf_mesh *m, fbf_model model, fbf_body **out, char *error)
{
    fbf_body_def def = example_def(m, MODULUS, 0.0, DENSITY);
    fbf_status st;
    int i;
    def.model = model;
    def.elastic_modulus = MODULUS; /* read by the elastic model only */
    def.poisson_ratio = 0.5;
    if ((st = fbf_body_create_ex(&def, out, error, FBF_ERROR_SIZE)) != FBF_OK) return st;
    for (i = 0; i < m->vertex_count; i++) /* the chest wall */
        if (m->positions[3 * i + 2] == 0.0 && (st = fbf_body_fix(*out, i, FBF_AXIS_ALL)) != FBF_OK)
            return strcpy(error, fbf_body_last_error(*out)), st;
    return FBF_OK;
}

/* Closes the paddles step by step; xyz receives the final shape. Returns 0, 1 (a step failed
 * or is not physical) or 2 (the library refuses the model or what it is asked to do with it,
 * FBF_E_UNSUPPORTED: r->ran stays 0). */
static int squeeze(const fbf_mesh *m, fbf_model model, result *r, double *xyz)
{
    const int n = m->vertex_count;
    const double a = r->radius, start = (1 + GAP) * a;
    fbf_body *body = NULL;
    char error[FBF_ERROR_SIZE];
    int id[2], k = 0, i, s, bad = 1;
    const clock_t t0 = clock();
    fbf_status st = make_body(m, model, &body, error);
    if (st != FBF_OK) {
        printf("%s model refused: %s\n", model_names[model == FBF_MODEL_FIBERS], error);
        bad = st == FBF_E_UNSUPPORTED ? 2 : 1;
        goto done;
    }
    for (s = UPPER; s <= LOWER; s++) {
        fbf_tool_def paddle = fbf_default_tool_def();
        paddle_pose(s == UPPER ? 1 : -1, start, paddle.position, paddle.rotation);
        if ((st = fbf_body_add_tool(body, &paddle, id + s)) != FBF_OK) goto fail;
    }
    r->separation[0] = 2000 * start, r->force[0] = 0;
    for (k = 1; k <= STEPS; k++) {
        const double half = start + (0.5 * SEPARATION - start) * k / STEPS;
        double beyond = 0;
        fbf_tool_contact c[2];
        for (s = UPPER; s <= LOWER; s++) {
            double p[3], q[4];
            paddle_pose(s == UPPER ? 1 : -1, half, p, q);
            if ((st = fbf_body_set_tool_pose(body, id[s], p, q)) != FBF_OK) goto fail;
        }
        if ((st = fbf_body_step(body, 1)) != FBF_OK ||
            (st = fbf_body_get_tool_contact(body, id[UPPER], c + UPPER)) != FBF_OK ||
            (st = fbf_body_get_tool_contact(body, id[LOWER], c + LOWER)) != FBF_OK ||
            (st = fbf_body_get_positions(body, xyz)) != FBF_OK)
            goto fail;
        r->fixed_inside = 0;
        for (i = 0; i < n; i++) {
            const double y = fabs(xyz[3 * i + 1]);
            if (fbf_body_get_fixed_axes(body, i)) r->fixed_inside += y > half;
            else beyond = fmax(beyond, y - half);
        }
        r->separation[k] = 2000 * half;
        r->force[k] = 1000 * c[UPPER].force[1];
        r->lower_force = -1000 * c[LOWER].force[1];
        r->area = c[UPPER].area, r->mean_pressure = c[UPPER].mean_pressure;
        r->active = c[UPPER].active_vertices;
        r->volume_change = fbf_body_get_volume(body) / fbf_body_get_rest_volume(body) - 1;
        if (r->force[k] < r->force[k - 1] || beyond > 1e-9 * a ||
            !(fabs(r->volume_change) <= 1e-9)) {
            fprintf(stderr, "%s, step %d is not physical: force %g N after %g N, a free vertex "
                    "%g m beyond a paddle, V/V0 - 1 = %g\n",
                    model_names[model == FBF_MODEL_FIBERS], k, r->force[k], r->force[k - 1],
                    beyond, r->volume_change);
            goto done;
        }
    }
    r->ran = 1;
    bad = 0;
    goto done;
fail:
    fprintf(st == FBF_E_UNSUPPORTED ? stdout : stderr, "%s model, step %d of %d: %s\n",
            model_names[model == FBF_MODEL_FIBERS], k, STEPS, fbf_body_get_last_error(body));
    bad = st == FBF_E_UNSUPPORTED ? 2 : 1;
done:
    r->seconds = (double)(clock() - t0) / CLOCKS_PER_SEC;
    fbf_body_destroy(body);
    return bad;
}

/* The dome at rest and compressed, the chest wall's fixed vertices marked, both paddles. */
static int write_picture(const char *path, const fbf_mesh *m, const result *r,
                         const double *compressed, const char *model)
{
    const double view[3] = {1, -0.35, -0.6}, up[3] = {0, 1, 0};
    unsigned *wall = calloc((size_t)m->vertex_count, sizeof *wall);
    char title[128];
    svg_tool paddles[2];
    svg_scene s;
    int i, p, rc;
    if (!wall) return -1;
    for (i = 0; i < m->vertex_count; i++)
        wall[i] = m->positions[3 * i + 2] == 0.0 ? FBF_AXIS_ALL : 0;
    memset(paddles, 0, sizeof paddles);
    for (p = 0; p < 2; p++) {
        const double side = p == UPPER ? 1 : -1;
        paddles[p].shape = SVG_TOOL_PLANE;
        paddles[p].normal[1] = -side; /* out of the solid, toward the breast */
        paddles[p].rest_center[1] = side * r->separation[0] / 2000;
        paddles[p].center[1] = side * r->separation[STEPS] / 2000;
        paddles[p].rest_center[2] = paddles[p].center[2] = 0.5 * r->height;
    }
    snprintf(title, sizeof title, "fiberfluid: 500 ml breast, CC view, paddles closed to 50 mm (%s)",
             model);
    svg_scene_init(&s);
    s.title = title;
    s.length_unit = "m", s.pressure_unit = "kPa", s.deformed_label = "compressed";
    s.note = "the chest wall (z = 0) fixed; where the paddles pass it, it stays inside them";
    s.vertex_count = m->vertex_count, s.rest = m->positions, s.deformed = compressed;
    s.triangle_count = m->triangle_count, s.triangles = m->triangles;
    memcpy(s.view, view, sizeof s.view);
    memcpy(s.up, up, sizeof s.up);
    s.fixed = wall;
    s.tool_count = 2, s.tools = paddles;
    s.volume_ratio = 1 + r->volume_change;
    rc = svg_write_scene(path, &s);
    free(wall);
    return rc;
}

/* The upper paddle's force against the separation, 500 and 800 ml. */
static int write_force(const char *path, const result *r, const char *model)
{
    char title[128];
    svg_plot p;
    int v;
    snprintf(title, sizeof title, "fiberfluid: CC compression, paddle force (%s model)", model);
    svg_plot_init(&p);
    p.title = title;
    p.xlabel = "paddle separation (mm)";
    p.ylabel = "upper paddle force (N)";
    p.series_count = 2;
    for (v = 0; v < 2; v++) {
        p.series[v].n = STEPS + 1;
        p.series[v].x = r[v].separation, p.series[v].y = r[v].force;
        p.series[v].label = v ? "800 ml" : "500 ml";
    }
    return svg_write_plot(path, &p);
}

static void print_row(const char *model, double volume, const result *r)
{
    printf("%-8s %4.0f %5.1f %5.1f %6.1f %8.2f %8.2f %8.1f %7.3f %6d %6d %6.2f %7.2f %6.2f %7.2f\n",
           model, 1e6 * volume, 1000 * r->radius, 1000 * r->height,
           100 * (1 - SEPARATION / (2 * r->radius)), r->force[STEPS], r->lower_force,
           1e4 * r->area, r->mean_pressure, r->active, r->fixed_inside, r->seconds,
           r->force[STEPS] / CLINIC_FORCE, r->force[STEPS] / (CLINIC_BREAST_SHARE * CLINIC_FORCE),
           r->mean_pressure / CLINIC_PRESSURE);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "out";
    result results[2][2];
    fbf_mesh meshes[2];
    double *shape[2][2] = {{NULL, NULL}, {NULL, NULL}};
    char path[1024];
    int mi, v, status = 1, pictured = 0;
    memset(results, 0, sizeof results);
    memset(meshes, 0, sizeof meshes);
    for (v = 0; v < 2; v++) {
        const double a = cbrt(volumes[v] / (2.0 / 3.0 * PI * ASPECT));
        if (fbf_mesh_dome(SEGMENTS, RINGS, a, ASPECT * a, NULL, meshes + v) != FBF_OK) goto done;
        for (mi = 0; mi < 2; mi++) {
            results[mi][v].radius = a, results[mi][v].height = ASPECT * a;
            shape[mi][v] = malloc(3 * sizeof(double) * (size_t)meshes[v].vertex_count);
            if (!shape[mi][v]) goto done;
        }
    }
    printf("CC view: dome %d x %d (%d vertices), h = %.1f a, chest wall fixed; E = %g kPa "
           "(Samani et al. 2007), fibers with Y = E (not calibrated: not a prediction), "
           "linear mode, gamma 0, no gravity; paddles closed to %g mm in %d steps\n\n", SEGMENTS,
           RINGS, meshes[0].vertex_count, ASPECT, MODULUS, 1000 * SEPARATION, STEPS);
    for (mi = 0; mi < 2; mi++)
        for (v = 0; v < 2; v++) {
            const int rc = squeeze(meshes + v, models[mi], &results[mi][v], shape[mi][v]);
            if (rc == 2) break; /* the library refuses this model: the next one */
            if (rc) goto done;
        }
    printf("%-8s %4s %5s %5s %6s %8s %8s %8s %7s %6s %6s %6s %7s %6s %7s\n", "model", "ml",
           "a mm", "h mm", "compr%", "paddle N", "lower N", "area cm2", "p kPa", "active",
           "wall in", "time s", "/122.5N", "/27N", "/2.3kPa");
    for (mi = 0; mi < 2; mi++)
        for (v = 0; v < 2; v++)
            if (results[mi][v].ran) print_row(model_names[mi], volumes[v], &results[mi][v]);
            else if (v == 0) printf("%-8s (refused by this library: not run)\n", model_names[mi]);
    printf("clinic (Sullivan et al. 1991): median %.1f N at %.1f mm; about %.0f %% (%.0f N) on the "
           "breast itself, ~%.1f kPa mean pressure (issue 21)\n", CLINIC_FORCE, CLINIC_THICKNESS,
           100 * CLINIC_BREAST_SHARE, CLINIC_BREAST_SHARE * CLINIC_FORCE, CLINIC_PRESSURE);
    printf("wall in: fixed chest-wall vertices inside a paddle at the end (a vertex fixed in all axes "
           "cannot be pushed: the paddles pass through the fixed wall; in the clinic they press on the "
           "chest wall there)\n");
    make_folder(dir);
    for (mi = 0; mi < 2; mi++) {
        if (!results[mi][0].ran || !results[mi][1].ran) continue;
        snprintf(path, sizeof path, "%s/mammography_force%s.svg", dir,
                 models[mi] == FBF_MODEL_FIBERS ? "" : "_elastic");
        if (write_force(path, results[mi], model_names[mi]) != 0) goto write_failed;
        if (pictured++) continue;
        snprintf(path, sizeof path, "%s/mammography.svg", dir);
        if (write_picture(path, meshes, &results[mi][0], shape[mi][0], model_names[mi]) != 0)
            goto write_failed;
        {
            fbf_mesh out = meshes[0];
            out.positions = shape[mi][0];
            snprintf(path, sizeof path, "%s/mammography.obj", dir);
            if (fbf_mesh_save_obj(path, &out) != FBF_OK) goto write_failed;
        }
    }
    printf("wrote %s/mammography_force*.svg, mammography.svg, mammography.obj\n", dir);
    status = results[1][0].ran && results[1][1].ran ? 0 : 1; /* the fiber model must run */
    goto done;
write_failed:
    fprintf(stderr, "cannot write %s (does the folder exist?)\n", path);
done:
    for (mi = 0; mi < 2; mi++)
        for (v = 0; v < 2; v++) free(shape[mi][v]);
    for (v = 0; v < 2; v++) fbf_mesh_free(meshes + v);
    return status;
}
