/* The C reference of the Python tests (tests/test_reference.py): runs one named case through the
 * C API and prints its results, one quantity a line: `name count v0 v1 ...` with every double as
 * %.17g (which reads back to the same double). The Python tests run the same case through the
 * package and compare bit for bit: same library, same inputs, identical doubles.
 *
 * Usage: ref_driver CASE [MESH_DIR]. Built by the tests with
 *   cc -std=c99 -I<repo>/include ref_driver.c -L<dir of libfiberfluid.so> -lfiberfluid -lm */
#include <fiberfluid.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(call)                                                                               \
    do {                                                                                          \
        fbf_status st_ = (call);                                                                  \
        if (st_ != FBF_OK) {                                                                      \
            fprintf(stderr, "%s:%d: %s: %s\n", __FILE__, __LINE__, #call,                         \
                    body ? fbf_body_last_error(body) : fbf_status_string(st_));                   \
            exit(1);                                                                              \
        }                                                                                         \
    } while (0)

static void print_doubles(const char *name, int n, const double *v)
{
    int i;
    printf("%s %d", name, n);
    for (i = 0; i < n; i++) printf(" %.17g", v[i]);
    printf("\n");
}

static void print_double(const char *name, double v) { print_doubles(name, 1, &v); }

static void print_state(const char *prefix, fbf_body *body)
{
    const int n = fbf_body_vertex_count(body);
    double *xyz = malloc(sizeof(double) * 3 * (size_t)n);
    char name[64];
    fbf_step_stats s;
    if (!xyz) exit(1);
    CHECK(fbf_body_get_positions(body, xyz));
    snprintf(name, sizeof name, "%spositions", prefix);
    print_doubles(name, 3 * n, xyz);
    CHECK(fbf_body_get_reactions(body, xyz));
    snprintf(name, sizeof name, "%sreactions", prefix);
    print_doubles(name, 3 * n, xyz);
    CHECK(fbf_body_get_contact_forces(body, xyz));
    snprintf(name, sizeof name, "%scontact_forces", prefix);
    print_doubles(name, 3 * n, xyz);
    snprintf(name, sizeof name, "%spressure", prefix);
    print_double(name, fbf_body_pressure(body));
    snprintf(name, sizeof name, "%svolume", prefix);
    print_double(name, fbf_body_volume(body));
    CHECK(fbf_body_get_stats(body, &s));
    printf("%sstats 10 %d %d %d %d %.17g %.17g %d %d %d %.17g\n", prefix, s.increments,
           s.rejected, s.volume_iterations, s.refactorizations, s.max_error, s.volume_error,
           s.krylov_iterations, s.column_solves, s.tool_blocked_vertices, s.tool_blocked_depth);
    printf("%sstate_hash 1 %llu\n", prefix, (unsigned long long)fbf_body_state_hash(body));
    free(xyz);
}

static void print_contact(const char *name, fbf_body *body, int id)
{
    fbf_tool_contact c;
    CHECK(fbf_body_get_tool_contact(body, id, &c));
    printf("%s 7 %.17g %.17g %.17g %.17g %.17g %d %d\n", name, c.force[0], c.force[1], c.force[2],
           c.area, c.mean_pressure, c.active_vertices, c.iterations);
}

static fbf_body_def def_of(const fbf_mesh *m, double young, double gamma, double rho)
{
    fbf_body_def def = fbf_default_body_def();
    def.vertex_count = m->vertex_count;
    def.positions = m->positions;
    def.triangle_count = m->triangle_count;
    def.triangles = m->triangles;
    def.young[0] = def.young[1] = def.young[2] = young;
    def.surface_tension = gamma;
    def.density = rho;
    return def;
}

static fbf_body *create(const fbf_body_def *def)
{
    fbf_body *body = NULL;
    char error[FBF_ERROR_SIZE];
    if (fbf_body_create_ex(def, &body, error, sizeof error) != FBF_OK) {
        fprintf(stderr, "create: %s\n", error);
        exit(1);
    }
    return body;
}

/* The paper's sphere (162 vertices, Y = gamma = 3) hung by its cap under gravity -10 z, stepped
 * in `increments` (README, "A host program"). */
static fbf_body *hung_sphere(fbf_mesh *m, int increments)
{
    const double g[3] = {0, 0, -10};
    fbf_body_def def;
    fbf_body *body;
    int i;
    CHECK(fbf_mesh_icosphere(2, 1.0, NULL, m));
    def = def_of(m, 3.0, 3.0, 1.0);
    body = create(&def);
    for (i = 0; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] >= 0.8) CHECK(fbf_body_fix(body, i, FBF_AXIS_ALL));
    CHECK(fbf_body_set_acceleration(body, g));
    CHECK(fbf_body_step(body, increments));
    return body;
}

/* A box's support function: |x|, |y| <= 2, 0 <= z <= 1 (the hull case's box). */
static void box_support(const double dir[3], double out[3], void *user)
{
    (void)user;
    out[0] = dir[0] >= 0 ? 2 : -2;
    out[1] = dir[1] >= 0 ? 2 : -2;
    out[2] = dir[2] >= 0 ? 1 : 0;
}

static const double flip[4] = {1, 0, 0, 0}; /* 180 degrees about x: a plane solid where z >= h */

int main(int argc, char **argv)
{
    const char *name = argc > 1 ? argv[1] : "";
    const char *dir = argc > 2 ? argv[2] : "../shared/meshes";
    fbf_body *body = NULL;
    fbf_mesh m;
    static double disp[3 * 162]; /* the elastic case's displacements */
    int i;

    if (!strcmp(name, "sphere") || !strcmp(name, "clone")) {
        /* The paper's sphere hung by its cap under gravity. */
        const double g2[3] = {0, 0, -12};
        body = hung_sphere(&m, 10);
        print_state("", body);
        if (!strcmp(name, "clone")) {
            fbf_body *copy = NULL, *orig = body;
            CHECK(fbf_body_clone(orig, &copy));
            body = copy;
            CHECK(fbf_body_set_acceleration(copy, g2));
            CHECK(fbf_body_step(copy, 5));
            print_state("clone_", copy);
            fbf_body_destroy(copy);
            body = orig;
        }
    } else if (!strcmp(name, "liver2")) {
        /* liver2 hung by its top (z > 15.6) under gravity, then a force, a new modulus and density. */
        const double g[3] = {0, 0, -10}, f[3] = {0.5, 0, -1}, y[3] = {40, 30, 20};
        char path[1024], error[FBF_ERROR_SIZE];
        fbf_body_def def;
        snprintf(path, sizeof path, "%s/liver2.obj", dir);
        if (fbf_mesh_load_obj(path, NULL, &m, error, sizeof error) != FBF_OK) {
            fprintf(stderr, "%s\n", error);
            return 1;
        }
        def = def_of(&m, 30.0, 3.0, 1.0);
        body = create(&def);
        for (i = 0; i < m.vertex_count; i++)
            if (m.positions[3 * i + 2] > 15.6) CHECK(fbf_body_fix(body, i, FBF_AXIS_ALL));
        CHECK(fbf_body_set_acceleration(body, g));
        CHECK(fbf_body_step(body, 4));
        print_state("", body);
        CHECK(fbf_body_set_force(body, 7, f));
        CHECK(fbf_body_set_young(body, y));
        CHECK(fbf_body_set_density(body, 1.1));
        CHECK(fbf_body_step(body, 2));
        print_state("second_", body);
    } else if (!strcmp(name, "plate") || !strcmp(name, "hull") || !strcmp(name, "support")) {
        /* A tool pressing the 162 sphere held at its equator: a plate (plane turned 180 degrees
         * about x), a box as a hull of 8 points, or the same box through a support function,
         * lowered from above in two steps. */
        const double hull[24] = {-2, -2, 0, 2, -2, 0, -2, 2, 0, 2, 2, 0,
                                 -2, -2, 1, 2, -2, 1, -2, 2, 1, 2, 2, 1};
        const double id_rot[4] = {0, 0, 0, 1};
        fbf_tool_def tool = fbf_default_tool_def();
        fbf_body_def def;
        double at[3] = {0, 0, 1.01};
        int id, k;
        CHECK(fbf_mesh_icosphere(2, 1.0, NULL, &m));
        def = def_of(&m, 3.0, 3.0, 1.0);
        body = create(&def);
        for (i = 0; i < m.vertex_count; i++)
            if (fabs(m.positions[3 * i + 2]) < 0.05) CHECK(fbf_body_fix(body, i, FBF_AXIS_ALL));
        if (!strcmp(name, "plate")) {
            tool.shape = FBF_TOOL_PLANE;
            memcpy(tool.rotation, flip, sizeof flip);
        } else if (!strcmp(name, "hull")) {
            tool.shape = FBF_TOOL_HULL;
            tool.points = hull;
            tool.point_count = 8;
        } else {
            tool.shape = FBF_TOOL_SUPPORT;
            tool.support = box_support;
            tool.center[2] = 0.5;
        }
        memcpy(tool.position, at, sizeof at);
        CHECK(fbf_body_add_tool(body, &tool, &id));
        for (k = 1; k <= 2; k++) {
            char label[32];
            at[2] -= 0.15;
            CHECK(fbf_body_set_tool_pose(body, id, at, tool.shape == FBF_TOOL_PLANE ? flip : id_rot));
            CHECK(fbf_body_step(body, 2));
            snprintf(label, sizeof label, "contact%d", k);
            print_contact(label, body, id);
        }
        print_state("", body);
    } else if (!strcmp(name, "nonlinear")) {
        /* Nonlinear mode with the exponential law and Euler stepping, a batch of forces, then a
         * new modulus and surface tension. */
        static double alpha = 5.0;
        const double g[3] = {0, -10, 0};
        const int vs[3] = {3, 5, 9};
        const double fs[9] = {0.1, 0, 0, 0, 0.2, 0, 0, 0, -0.3};
        fbf_body_def def;
        CHECK(fbf_mesh_icosphere(1, 1.0, NULL, &m));
        def = def_of(&m, 3.0, 1.0, 1.0);
        def.mode = FBF_MODE_NONLINEAR;
        def.stepping = FBF_STEPPING_EULER;
        def.young_law = fbf_young_exponential;
        def.young_law_user = &alpha;
        body = create(&def);
        for (i = 0; i < m.vertex_count; i++)
            if (m.positions[3 * i + 1] >= 0.8) CHECK(fbf_body_fix(body, i, FBF_AXIS_ALL));
        CHECK(fbf_body_set_acceleration(body, g));
        CHECK(fbf_body_set_forces(body, 3, vs, fs));
        CHECK(fbf_body_step(body, 5));
        print_state("", body);
        CHECK(fbf_body_set_young(body, (const double[3]){4, 4, 4}));
        CHECK(fbf_body_set_surface_tension(body, 1.2));
        CHECK(fbf_body_step(body, 4));
        print_state("second_", body);
    } else if (!strcmp(name, "grab")) {
        /* The 162 sphere hung by its cap under gravity, grabbed on its side (smooth), dragged in
         * two steps, a second (rigid) grab on the other side; then the first released. */
        const double side[3] = {1, 0, 0}, other[3] = {-1, 0, 0};
        const double d1[3] = {0.05, 0, 0}, d2[3] = {0.1, 0.02, 0}, d3[3] = {-0.05, 0, 0.01};
        double f[3], w[162];
        int id, id2, v[162], count;
        body = hung_sphere(&m, 4);
        CHECK(fbf_body_grab(body, side, 0.5, &id));
        CHECK(fbf_body_move_grab(body, id, d1));
        CHECK(fbf_body_step(body, 1));
        CHECK(fbf_body_move_grab(body, id, d2));
        CHECK(fbf_body_grab_ex(body, other, 0.45, FBF_GRAB_RIGID, &id2));
        CHECK(fbf_body_move_grab(body, id2, d3));
        CHECK(fbf_body_step(body, 2));
        print_state("", body);
        CHECK(fbf_body_get_grab_force(body, id, f));
        print_doubles("force", 3, f);
        CHECK(fbf_body_get_grab_force(body, id2, f));
        print_doubles("force2", 3, f);
        CHECK(fbf_body_get_grab_vertices(body, id, 162, v, w, &count));
        print_doubles("weights", count, w);
        for (i = 0; i < count; i++) w[i] = v[i];
        print_doubles("vertices", count, w);
        CHECK(fbf_body_release_grab(body, id));
        CHECK(fbf_body_step(body, 2));
        print_state("second_", body);
    } else if (!strcmp(name, "elastic")) {
        /* The elastic model (E = 32.5, nu = 0.5) on the 162 sphere hung by its cap under
         * gravity 1 in 3 increments, then a force on vertex 7 in 2 more. */
        const double g[3] = {0, 0, -1}, f[3] = {0.03, 0, -0.05};
        fbf_body_def def;
        CHECK(fbf_mesh_icosphere(2, 1.0, NULL, &m));
        def = def_of(&m, 3.0, 0.0, 1.0);
        def.model = FBF_MODEL_ELASTIC;
        def.elastic_modulus = 32.5;
        def.poisson_ratio = 0.5;
        body = create(&def);
        for (i = 0; i < m.vertex_count; i++)
            if (m.positions[3 * i + 2] >= 0.8) CHECK(fbf_body_fix(body, i, FBF_AXIS_ALL));
        CHECK(fbf_body_set_acceleration(body, g));
        CHECK(fbf_body_step(body, 3));
        print_state("", body);
        CHECK(fbf_body_get_displacements(body, disp));
        print_doubles("displacements", 3 * m.vertex_count, disp);
        CHECK(fbf_body_set_force(body, 7, f));
        CHECK(fbf_body_step(body, 2));
        print_state("second_", body);
    } else {
        fprintf(stderr, "usage: ref_driver sphere|clone|liver2|plate|hull|support|nonlinear|grab|elastic [mesh dir]\n");
        return 2;
    }
    fbf_body_destroy(body);
    fbf_mesh_free(&m);
    return 0;
}
