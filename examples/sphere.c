/* The paper's sphere (NOTES.md): radius 1, 162 vertices, the cap z >= 0.8 fixed, Y = gamma = 3,
 * rho = 1; gravity grows to 10 in 10 steps (linear mode: one LU, then back-substitutions), then
 * a force -300 (1, 1, 1) pulls the free vertex nearest (-1, -1, -1)/sqrt(3).
 * Usage: sphere [output folder, default out]. Writes there sphere_rest.obj, sphere_deformed.obj
 * (after the pull), sphere.svg (rest and after gravity, the paper's Fig. 4) and sphere_pulled.svg
 * (rest and after the pull: a point load of 520 on this soft a body, in linear mode, moves far). */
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
        write_svg(dir, "sphere_pulled.svg", "fiberfluid: the sphere, then -300 (1, 1, 1) on one vertex",
                  m, deformed))
        return 1;
    printf("wrote %s/sphere_rest.obj, sphere_deformed.obj, sphere.svg, sphere_pulled.svg\n", dir);
    return 0;
}

static int run(fbf_body *body, const fbf_mesh *m, int pulled, int bottom, double *sagged,
               double *deformed)
{
    const double gravity_step[3] = {0, 0, -1}, pull[3] = {-300, -300, -300};
    double a[3] = {0, 0, 0};
    int step, k;
    printf("%4s %14s %14s %14s\n", "step", "bottom z", "P", "volume");
    printf("%4d %14.9f %14.9f %14.9f\n", 0, m->positions[3 * bottom + 2], 0.0,
           fbf_body_volume(body));
    for (step = 1; step <= 11; step++) {
        if (step <= 10) { /* gravity grows by 1 per step */
            for (k = 0; k < 3; k++) a[k] += gravity_step[k];
            if (report(fbf_body_set_acceleration(body, a), "set_acceleration", body)) return 1;
        } else if (report(fbf_body_set_force(body, pulled, pull), "set_force", body)) {
            return 1;
        }
        if (report(fbf_body_step(body, 1), "step", body)) return 1;
        if (report(fbf_body_get_positions(body, deformed), "get_positions", body)) return 1;
        printf("%4d %14.9f %14.9f %14.9f%s\n", step, deformed[3 * bottom + 2],
               fbf_body_pressure(body), fbf_body_volume(body), step == 11 ? "  (pulled)" : "");
        if (step == 10) memcpy(sagged, deformed, 3 * sizeof(double) * (size_t)m->vertex_count);
    }
    return 0;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "out";
    fbf_body_def def = fbf_default_body_def();
    fbf_body *body = NULL;
    fbf_mesh m;
    int *fixed, i, fixed_count = 0, status = 1;
    double *deformed, *sagged;
    char error[256];

    if (report(fbf_mesh_icosphere(2, 1.0, NULL, &m), "icosphere", NULL)) return 1;
    def.vertex_count = m.vertex_count;
    def.positions = m.positions;
    def.triangle_count = m.triangle_count;
    def.triangles = m.triangles;
    def.young[0] = def.young[1] = def.young[2] = 3.0; /* kN/m^2 */
    def.surface_tension = 3.0;                         /* kN/m */
    def.density = 1.0;                                 /* t/m^3 */
    fixed = calloc((size_t)m.vertex_count, sizeof *fixed);
    deformed = calloc(3 * (size_t)m.vertex_count, sizeof *deformed);
    sagged = calloc(3 * (size_t)m.vertex_count, sizeof *sagged);
    if (!fixed || !deformed || !sagged) goto done;
    if (fbf_body_create_ex(&def, &body, error, sizeof error) != FBF_OK) {
        fprintf(stderr, "create: %s\n", error);
        goto done;
    }
    for (i = 0; i < m.vertex_count; i++) {
        fixed[i] = m.positions[3 * i + 2] >= 0.8 - 1e-9; /* the cap of height 0.2 */
        fixed_count += fixed[i];
        if (fixed[i] && report(fbf_body_fix(body, i, FBF_AXIS_ALL), "fix", body)) goto done;
    }
    printf("%d vertices, %d fixed in the cap; pulled vertex %d\n", m.vertex_count, fixed_count,
           nearest_free_vertex(&m, fixed));
    if (run(body, &m, nearest_free_vertex(&m, fixed), lowest_vertex(&m), sagged, deformed))
        goto done;
    status = write_outputs(dir, &m, sagged, deformed);
done:
    fbf_body_destroy(body);
    fbf_mesh_free(&m);
    free(fixed);
    free(deformed);
    free(sagged);
    return status;
}
