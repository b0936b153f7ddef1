/* A concave organ: SOFA's liver2.obj (1170 vertices) resting on its lowest vertices, sagging
 * under gravity, with the fibers that leave the liver culled (docs/method.md, "Concave objects").
 * Usage: liver [output folder, default out] [mesh, default ../shared/meshes/liver2.obj].
 * Prints the kept-fiber fraction; writes liver_rest.obj, liver_deformed.obj and liver.svg. */
#include "example_def.h"
#include <fiberfluid.h>

#include "svg.h"

#include <stdio.h>
#include <stdlib.h>

static int fail(const char *what, fbf_status st, const char *detail)
{
    fprintf(stderr, "%s: %s (%s)\n", what, fbf_status_string(st), detail ? detail : "");
    return 1;
}

/* Fixes the vertices within 5 % of the height above the lowest one (y is up in SOFA's files). */
static int fix_lowest(fbf_body *body, const fbf_mesh *m)
{
    double lo = m->positions[1], hi = m->positions[1];
    int i, fixed = 0;
    for (i = 0; i < m->vertex_count; i++) {
        const double y = m->positions[3 * i + 1];
        lo = y < lo ? y : lo;
        hi = y > hi ? y : hi;
    }
    for (i = 0; i < m->vertex_count; i++)
        if (m->positions[3 * i + 1] <= lo + 0.05 * (hi - lo)) {
            fbf_body_fix(body, i, FBF_AXIS_ALL);
            fixed++;
        }
    return fixed;
}

static int run(const char *dir, fbf_mesh *m)
{
    const double gravity[3] = {0.0, -10.0, 0.0};
    fbf_body_def def = example_def(m, 30.0, 3.0, 1.0);
    fbf_body *body = NULL;
    fbf_mesh deformed = *m;
    fbf_timings t;
    double *xyz = malloc(3 * sizeof *xyz * (size_t)m->vertex_count);
    const double pairs = 0.5 * m->vertex_count * (m->vertex_count - 1.0);
    char error[256], path[1024];
    fbf_status st;
    int fixed;
    def.cull_concave = 1;
    if (!xyz) return fail("liver", FBF_E_NOMEM, NULL);
    if ((st = fbf_body_create_ex(&def, &body, error, sizeof error)) != FBF_OK) {
        free(xyz);
        return fail("create", st, error);
    }
    fixed = fix_lowest(body, m);
    printf("%d vertices, %d triangles, %d fixed; kept fibers %lld of %.0f (%.1f %%)\n",
           m->vertex_count, m->triangle_count, fixed, fbf_body_fiber_count(body), pairs,
           100.0 * fbf_body_fiber_count(body) / pairs);
    fbf_body_set_acceleration(body, gravity);
    if ((st = fbf_body_step(body, 5)) != FBF_OK) {
        fail("step", st, fbf_body_last_error(body));
        fbf_body_destroy(body);
        free(xyz);
        return 1;
    }
    fbf_body_get_timings(body, &t);
    printf("5 increments: assembly %.3f s, factor %.3f s, solve %.3f s; P = %g, volume %g\n",
           t.assembly, t.factor, t.solve, fbf_body_pressure(body), fbf_body_volume(body));
    fbf_body_get_positions(body, xyz);
    deformed.positions = xyz;
    snprintf(path, sizeof path, "%s/liver_rest.obj", dir);
    st = fbf_mesh_save_obj(path, m);
    snprintf(path, sizeof path, "%s/liver_deformed.obj", dir);
    if (st == FBF_OK) st = fbf_mesh_save_obj(path, &deformed);
    snprintf(path, sizeof path, "%s/liver.svg", dir);
    if (st == FBF_OK) {
        const double view[3] = {0.4, -0.3, -1.0};
    const double up[3] = {0, 1, 0};
        if (svg_write_pair(path, "fiberfluid: liver2 under gravity, concave fibers culled",
                           m->vertex_count, m->positions, xyz, m->triangle_count, m->triangles,
                           view, up) != 0)
            st = FBF_E_IO;
    }
    if (st == FBF_OK) printf("wrote %s/liver_rest.obj, liver_deformed.obj, liver.svg\n", dir);
    else fail("write", st, dir);
    fbf_body_destroy(body);
    free(xyz);
    return st != FBF_OK;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "out";
    const char *file = argc > 2 ? argv[2] : "../shared/meshes/liver2.obj";
    char error[256];
    fbf_mesh m;
    fbf_status st = fbf_mesh_load_obj(file, NULL, &m, error, sizeof error);
    int status;
    if (st != FBF_OK) return fail(file, st, error);
    status = run(dir, &m);
    fbf_mesh_free(&m);
    return status;
}
