/* The paddle press of `fiberfluid run` written out in C against the public API, printing the
 * per-step history of HISTORY's schema (python/src/fiberfluid/_results.py, the CLI's --json
 * "history") with %.17g: the stand-in the Python History is compared with bit for bit.
 *
 *   press_driver MESH STEPS YOUNG GAMMA GZ FIX_SPEC MOVE_Z
 * lower plane at z = min (normal +z), upper at z = max + 0.01 (normal -z) moved by (0, 0, MOVE_Z)
 * over the run, gravity (0, 0, GZ) ramped, as cli/run.c targets() and cli/tools.c do. */
#include <fiberfluid.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void rotation_to(const double normal[3], double q[4]) /* cli/tools.c */
{
    const double len = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    const double n[3] = {normal[0] / len, normal[1] / len, normal[2] / len};
    double w = 1 + n[2], s;
    if (w < 1e-12) {
        q[0] = 1, q[1] = q[2] = q[3] = 0;
        return;
    }
    q[0] = -n[1], q[1] = n[0], q[2] = 0, q[3] = w;
    s = sqrt(q[0] * q[0] + q[1] * q[1] + q[3] * q[3]);
    q[0] /= s, q[1] /= s, q[3] /= s;
}

static void row(fbf_body *b, int step, int steps, const int *ids, double p0[][3], double *u)
{
    fbf_tool_contact c;
    double pos[3], q[4], best = 0;
    const double v = fbf_body_get_volume(b);
    int i, t, n = fbf_body_get_vertex_count(b);
    fbf_body_get_displacements(b, u);
    for (i = 0; i < n; i++) {
        const double *x = u + 3 * i, m = sqrt((x[0] * x[0] + x[1] * x[1]) + x[2] * x[2]);
        if (m > best) best = m;
    }
    printf("%d %.17g %.17g %.17g %.17g %.17g", step, (double)step / steps,
           fbf_body_get_pressure(b), v, v / fbf_body_get_rest_volume(b), best);
    for (t = 0; t < 2; t++) {
        double d[3];
        int k;
        fbf_body_get_tool_pose(b, ids[t], pos, q);
        fbf_body_get_tool_contact(b, ids[t], &c);
        for (k = 0; k < 3; k++) d[k] = pos[k] - p0[t][k];
        printf(" %.17g %.17g %.17g %.17g %.17g %.17g %d", sqrt((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]),
               c.force[0], c.force[1], c.force[2],
               sqrt((c.force[0] * c.force[0] + c.force[1] * c.force[1]) + c.force[2] * c.force[2]),
               c.area, c.active_vertices);
    }
    printf("\n");
}

int main(int argc, char **argv)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b = NULL;
    char err[FBF_ERROR_SIZE];
    unsigned char *mark;
    unsigned axes;
    double lo, hi, point[2][3] = {{0, 0, 0}, {0, 0, 0}}, normal[2][3] = {{0, 0, 1}, {0, 0, -1}};
    double move[2][3] = {{0, 0, 0}, {0, 0, 0}}, g[3] = {0, 0, 0}, *u, p0[2][3];
    int i, s, steps, t, ids[2];
    if (argc != 8) return fprintf(stderr, "usage: press_driver MESH STEPS Y GAMMA GZ FIX MOVE_Z\n"), 2;
    if (fbf_mesh_load_obj(argv[1], NULL, &m, err, sizeof err) != FBF_OK) return fprintf(stderr, "%s\n", err), 1;
    steps = atoi(argv[2]);
    g[2] = atof(argv[5]);
    move[1][2] = atof(argv[7]);
    def = fbf_default_body_def();
    def.vertex_count = m.vertex_count, def.positions = m.positions;
    def.triangle_count = m.triangle_count, def.triangles = m.triangles;
    def.young[0] = def.young[1] = def.young[2] = atof(argv[3]);
    def.surface_tension = atof(argv[4]);
    def.density = 1.0;
    if (fbf_body_create_ex(&def, &b, err, sizeof err) != FBF_OK) return fprintf(stderr, "%s\n", err), 1;
    mark = calloc((size_t)m.vertex_count, 1);
    u = calloc(3 * (size_t)m.vertex_count, sizeof *u);
    if (fbf_select_vertices(argv[6], m.vertex_count, m.positions, 2, mark, NULL, &axes, err,
                            sizeof err) != FBF_OK)
        return fprintf(stderr, "%s\n", err), 1;
    for (i = 0; i < m.vertex_count; i++)
        if (mark[i]) fbf_body_fix(b, i, axes);
    lo = hi = m.positions[2];
    for (i = 0; i < m.vertex_count; i++)
        lo = fmin(lo, m.positions[3 * i + 2]), hi = fmax(hi, m.positions[3 * i + 2]);
    point[0][2] = lo + 0, point[1][2] = hi + 0.01;
    for (t = 0; t < 2; t++) {
        fbf_tool_def td = fbf_default_tool_def();
        int k;
        td.shape = FBF_TOOL_PLANE;
        for (k = 0; k < 3; k++) td.position[k] = point[t][k] + move[t][k] * 0 / 1;
        rotation_to(normal[t], td.rotation);
        if (fbf_body_add_tool(b, &td, ids + t) != FBF_OK) return fprintf(stderr, "tool\n"), 1;
        fbf_body_get_tool_pose(b, ids[t], p0[t], td.rotation);
    }
    row(b, 0, steps, ids, p0, u);
    for (s = 1; s <= steps; s++) {
        double a[3], p[3], q[4];
        int k;
        for (k = 0; k < 3; k++) a[k] = g[k] * s / steps;
        fbf_body_set_acceleration(b, a);
        for (t = 0; t < 2; t++) {
            for (k = 0; k < 3; k++) p[k] = point[t][k] + move[t][k] * s / steps;
            rotation_to(normal[t], q);
            fbf_body_set_tool_pose(b, ids[t], p, q);
        }
        if (fbf_body_step(b, 1) != FBF_OK) return fprintf(stderr, "%s\n", fbf_body_get_last_error(b)), 1;
        row(b, s, steps, ids, p0, u);
    }
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    free(mark), free(u);
    return 0;
}
