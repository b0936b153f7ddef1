/* The paper's sphere (docs/method.md): radius 1, 162 vertices, cap z >= 0.8 fixed, Y = gamma = 3,
 * rho = 1. First the paper's loads in linear mode: gravity grows to 10 in 10 steps (one
 * factorization, then back-substitutions), then the paper's force -300 (1, 1, 1) on the free
 * vertex nearest (-1, -1, -1)/sqrt(3) in one increment, which fiberfluid refuses (the membrane
 * folds: FBF_E_DIVERGED, and the body stays as it was). Then a pull the body can carry, -3 (1, 1,
 * 1), in nonlinear mode with a tolerance. The tables print V/V0 - 1: the fluid keeps its volume.
 * Usage: sphere [output folder, default out]. Writes there sphere_rest.obj, sphere_deformed.obj
 * (after the pull), sphere.svg (rest and after gravity, the paper's Fig. 4) and sphere_pulled.svg
 * (rest and after the pull). */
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

static int report(fbf_status st, const char *what, const fbf_body *body)
{
    if (st != FBF_OK)
        fprintf(stderr, "%s: %s (%s)\n", what, fbf_status_string(st),
                body ? fbf_body_last_error(body) : "");
    return st != FBF_OK;
}

static int nearest_free_vertex(const fbf_mesh *m, const int *fixed)
{
    const double target[3] = {-1 / sqrt(3.0), -1 / sqrt(3.0), -1 / sqrt(3.0)};
    int i, k, best = -1;
    double best_d = HUGE_VAL;
    for (i = 0; i < m->vertex_count; i++) {
        double d = 0;
        if (fixed[i]) continue;
        for (k = 0; k < 3; k++) d += pow(m->positions[3 * i + k] - target[k], 2);
        if (d < best_d) best_d = d, best = i;
    }
    return best;
}

static int lowest_vertex(const fbf_mesh *m)
{
    int i, low = 0;
    for (i = 1; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] < m->positions[3 * low + 2]) low = i;
    return low;
}

static int write_svg(const char *dir, const char *name, const char *title, const fbf_mesh *m,
                     const double *deformed)
{
    const double view[3] = {-1, 2, -0.4};
    const double up[3] = {0, 0, 1};
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (svg_write_pair(path, title, m->vertex_count, m->positions, deformed, m->triangle_count,
                       m->triangles, view, up) != 0) {
        fprintf(stderr, "cannot write %s\n", path);
        return 1;
    }
    return 0;
}

static int write_outputs(const char *dir, fbf_mesh *m, const double *sagged,
                         const double *deformed)
{
    char path[1024];
    fbf_mesh out = *m;
    make_folder(dir);
    snprintf(path, sizeof path, "%s/sphere_rest.obj", dir);
    if (report(fbf_mesh_save_obj(path, m), path, NULL)) return 1;
    out.positions = (double *)deformed;
    snprintf(path, sizeof path, "%s/sphere_deformed.obj", dir);
    if (report(fbf_mesh_save_obj(path, &out), path, NULL)) return 1;
    if (write_svg(dir, "sphere.svg", "fiberfluid: the paper's sphere under gravity 10", m, sagged) ||
        write_svg(dir, "sphere_pulled.svg", "fiberfluid: gravity 10, then -3 (1, 1, 1) on one "
                  "vertex (nonlinear)", m, deformed))
        return 1;
    printf("wrote %s/sphere_rest.obj, sphere_deformed.obj, sphere.svg, sphere_pulled.svg\n", dir);
    return 0;
}

static void print_row(const char *what, const fbf_body *body, const double *xyz, int bottom,
                      int pulled)
{
    const double *u = xyz + 3 * pulled;
    fbf_step_stats stats;
    fbf_body_get_stats(body, &stats);
    printf("%-22s %12.6f %12.4f %12.6f %12.3e %6d %6d\n", what, xyz[3 * bottom + 2],
           fbf_body_pressure(body), sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]),
           fbf_body_volume(body) / fbf_body_rest_volume(body) - 1.0, stats.increments,
           stats.rejected);
}

static int step_and_print(fbf_body *body, int increments, const char *what, int bottom,
                          int pulled, double *xyz)
{
    fbf_status st = fbf_body_step(body, increments);
    if (st != FBF_OK) {
        printf("%-22s refused: %s (%s)\n", what, fbf_status_string(st),
               fbf_body_last_error(body));
        return 1;
    }
    if (report(fbf_body_get_positions(body, xyz), "get_positions", body)) return -1;
    print_row(what, body, xyz, bottom, pulled);
    return 0;
}

/* The paper's load: gravity grows by 1 per step to 10 (xyz receives the sagged shape), then the
 * pull, in one increment. Returns -1 on an unexpected failure. */
static int paper_loads(fbf_body *body, int bottom, int pulled, double *xyz)
{
    const double pull[3] = {-300, -300, -300};
    double a[3] = {0, 0, 0}, keep[3 * 162];
    char what[32];
    int step;
    for (step = 1; step <= 10; step++) {
        a[2] = -step;
        snprintf(what, sizeof what, "gravity %d", step);
        if (report(fbf_body_set_acceleration(body, a), "set_acceleration", body) ||
            step_and_print(body, 1, what, bottom, pulled, xyz) != 0)
            return -1;
    }
    memcpy(keep, xyz, sizeof keep);
    if (report(fbf_body_set_force(body, pulled, pull), "set_force", body)) return -1;
    if (step_and_print(body, 1, "pull -300 (1,1,1)", bottom, pulled, xyz) < 0) return -1;
    memcpy(xyz, keep, sizeof keep); /* the refused pull left the body as it was */
    return 0;
}

/* The physical pull: nonlinear mode, a tolerance, a force the membrane can carry. */
static int physical_pull(fbf_body *body, int bottom, int pulled, double *xyz)
{
    const double g[3] = {0, 0, -10}, pull[3] = {-3, -3, -3};
    if (report(fbf_body_set_acceleration(body, g), "set_acceleration", body) ||
        step_and_print(body, 10, "gravity 10", bottom, pulled, xyz) != 0 ||
        report(fbf_body_set_force(body, pulled, pull), "set_force", body) ||
        step_and_print(body, 10, "pull -3 (1,1,1)", bottom, pulled, xyz) != 0)
        return -1;
    return 0;
}

static void print_header(const char *title)
{
    printf("\n%s\n%-22s %12s %12s %12s %12s %6s %6s\n", title, "load", "bottom z", "P",
           "|u pulled|", "V/V0 - 1", "incr", "halved");
}

static fbf_status make_body(const fbf_mesh *m, fbf_mode mode, double tolerance,
                            fbf_body **out)
{
    fbf_body_def def = example_def(m, 3.0, 3.0, 1.0); /* kN/m^2, kN/m, t/m^3 */
    char error[256];
    fbf_status st;
    int i;
    def.mode = mode;
    def.tolerance = tolerance;
    if ((st = fbf_body_create_ex(&def, out, error, sizeof error)) != FBF_OK) {
        fprintf(stderr, "create: %s\n", error);
        return st;
    }
    for (i = 0; i < m->vertex_count; i++) /* the cap of height 0.2 */
        if (m->positions[3 * i + 2] >= 0.8 - 1e-9 &&
            report(st = fbf_body_fix(*out, i, FBF_AXIS_ALL), "fix", *out))
            return st;
    return FBF_OK;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "out";
    fbf_body *paper = NULL, *pulling = NULL;
    fbf_mesh m;
    int *fixed, i, status = 1;
    double *deformed, *sagged;

    if (report(fbf_mesh_icosphere(2, 1.0, NULL, &m), "icosphere", NULL)) return 1;
    fixed = calloc((size_t)m.vertex_count, sizeof *fixed);
    deformed = calloc(3 * (size_t)m.vertex_count, sizeof *deformed);
    sagged = calloc(3 * (size_t)m.vertex_count, sizeof *sagged);
    if (!fixed || !deformed || !sagged) goto done;
    for (i = 0; i < m.vertex_count; i++) fixed[i] = m.positions[3 * i + 2] >= 0.8 - 1e-9;
    if (make_body(&m, FBF_MODE_LINEAR, 0.0, &paper) != FBF_OK ||
        make_body(&m, FBF_MODE_NONLINEAR, 1e-3, &pulling) != FBF_OK)
        goto done;
    printf("%d vertices, the cap z >= 0.8 fixed; pulled vertex %d; exact volume, midpoint "
           "steps\n", m.vertex_count, nearest_free_vertex(&m, fixed));
    print_header("The paper's loads, linear mode (one factorization):");
    if (paper_loads(paper, lowest_vertex(&m), nearest_free_vertex(&m, fixed), sagged) < 0)
        goto done;
    print_header("A pull the body can carry, nonlinear mode, tolerance 1e-3:");
    if (physical_pull(pulling, lowest_vertex(&m), nearest_free_vertex(&m, fixed), deformed) < 0)
        goto done;
    status = write_outputs(dir, &m, sagged, deformed);
done:
    fbf_body_destroy(paper);
    fbf_body_destroy(pulling);
    fbf_mesh_free(&m);
    free(fixed);
    free(deformed);
    free(sagged);
    return status;
}
