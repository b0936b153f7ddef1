/* A consumer of the installed library (tests/cmake/CMakeLists.txt): creates a body, steps it
 * once, and prints the version of the library it runs with. */
#include <fiberfluid.h>

#include <stdio.h>
#include <string.h>

int main(void)
{
    fbf_mesh m;
    fbf_body_def def = fbf_default_body_def();
    fbf_body *body = NULL;
    const double gravity[3] = {0, 0, -1};
    char error[FBF_ERROR_SIZE];
    int i;

    printf("fiberfluid %s (header %s, CMake package %s)\n", fbf_version_string(),
           FBF_VERSION_STRING, FBF_FOUND_VERSION);
    if (strcmp(fbf_version_string(), FBF_VERSION_STRING) != 0 ||
        strcmp(fbf_version_string(), FBF_FOUND_VERSION) != 0) {
        fprintf(stderr, "version mismatch\n");
        return 1;
    }
    if (fbf_mesh_icosphere(2, 1.0, NULL, &m) != FBF_OK) return 1;
    def.vertex_count = m.vertex_count;
    def.positions = m.positions;
    def.triangle_count = m.triangle_count;
    def.triangles = m.triangles;
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 1.0;
    if (fbf_body_create_ex(&def, &body, error, sizeof error) != FBF_OK) {
        fprintf(stderr, "create: %s\n", error);
        fbf_mesh_free(&m);
        return 1;
    }
    for (i = 0; i < m.vertex_count; i++)
        if (m.positions[3 * i + 2] >= 0.8) fbf_body_fix(body, i, FBF_AXIS_ALL);
    if (fbf_body_set_acceleration(body, gravity) != FBF_OK || fbf_body_step(body, 1) != FBF_OK) {
        fprintf(stderr, "step: %s\n", fbf_body_last_error(body));
        fbf_body_destroy(body);
        fbf_mesh_free(&m);
        return 1;
    }
    printf("one step: P = %g, volume %g\n", fbf_body_pressure(body), fbf_body_volume(body));
    fbf_body_destroy(body);
    fbf_mesh_free(&m);
    return 0;
}
