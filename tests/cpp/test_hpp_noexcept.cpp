// include/fiberfluid.hpp in an engine built with -fno-exceptions (make test-cpp builds this file
// so): only the try_ forms and the getters that cannot fail are declared. The same sphere is
// hung, stepped and read, errors come back as statuses with their messages, and a Tool is
// added, posed and removed. Built with -DFBF_TEST_USE_THROWING it calls a throwing form, which
// must not compile (make test-cpp checks that the compiler refuses it).
#include <fiberfluid.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#if FBF_HPP_EXCEPTIONS
#error "this file is built with -fno-exceptions or -DFBF_NO_EXCEPTIONS"
#endif

namespace {
int checks = 0, failures = 0;
#define CHECK(cond)                                                                            \
    do {                                                                                       \
        checks++;                                                                              \
        if (!(cond)) {                                                                         \
            failures++;                                                                        \
            std::printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);                        \
        }                                                                                      \
    } while (0)
} // namespace

int main()
{
    fbf::Mesh mesh;
    CHECK(fbf::Mesh::try_icosphere(2, 1.0, mesh) == FBF_OK && mesh.vertex_count() == 162);

    fbf_body_def def = fbf_default_body_def();
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 1.0;
    fbf::Body body;
    fbf::ErrorText error;
    CHECK(fbf::Body::try_create(mesh, def, body, &error) == FBF_OK && error.empty());
    std::vector<int> cap;
    for (int i = 0; i < mesh.vertex_count(); i++)
        if (mesh.vertex(i)[2] >= 0.8) cap.push_back(i);
    CHECK(body.try_fix_many(cap) == FBF_OK);
    CHECK(body.try_set_acceleration({0, 0, -0.5}) == FBF_OK);
    CHECK(body.try_step(4) == FBF_OK);

    std::vector<double> xyz(3 * static_cast<std::size_t>(body.vertex_count()));
    std::vector<float> xyz_f(xyz.size());
    CHECK(body.try_get_positions(xyz) == FBF_OK && body.try_get_positions(xyz_f) == FBF_OK);
    double sag = 0.0;
    for (std::size_t i = 2; i < xyz.size(); i += 3)
        sag = std::fmax(sag, mesh.positions()[i] - xyz[i]);
    CHECK(sag > 1e-3 && body.volume() > 0.0 && !std::isnan(body.pressure()));
    fbf_step_stats stats;
    CHECK(body.try_get_stats(stats) == FBF_OK && stats.increments == 4);

    // Errors: statuses and messages, no exceptions.
    CHECK(body.try_fix(100000) == FBF_E_INVALID_ARGUMENT);
    CHECK(std::strlen(body.last_error()) > 0 &&
          std::strcmp(body.last_error(), fbf_body_last_error(body.get())) == 0);
    double too_small[6];
    CHECK(body.try_get_displacements(too_small) == FBF_E_INVALID_ARGUMENT);
    CHECK(std::strstr(body.last_error(), "3N") != nullptr);

    fbf::Mesh open;
    CHECK(fbf::Mesh::try_octahedron(1.0, open) == FBF_OK);
    open.c_mesh().triangle_count -= 1;
    fbf::Body bad;
    CHECK(fbf::Body::try_create(open, fbf_default_body_def(), bad, &error) == FBF_E_BAD_MESH);
    CHECK(bad.empty() && !error.empty());
    open.c_mesh().triangle_count += 1;
    fbf::Mesh missing;
    CHECK(fbf::Mesh::try_load_obj("/nonexistent/organ.obj", missing, &error) == FBF_E_IO);
    CHECK(missing.empty() && !error.empty());

    // A tool, the deformed mesh, a clone.
    {
        fbf::Tool tool;
        CHECK(body.try_add_tool(fbf::ToolDef::sphere(0.3).at({0, 0, -1.5}), tool) == FBF_OK);
        CHECK(tool.try_set_pose({0, 0, -1.2}) == FBF_OK && body.try_step(2) == FBF_OK);
        fbf_tool_contact contact;
        CHECK(tool.try_contact(contact) == FBF_OK && contact.active_vertices > 0);
        fbf::Body copy;
        CHECK(body.try_clone(copy) == FBF_E_UNSUPPORTED && copy.empty());
    }
    CHECK(body.try_step(1) == FBF_OK);
    fbf::Body copy;
    CHECK(body.try_clone(copy) == FBF_OK && copy.state_hash() == body.state_hash());
    fbf::Mesh deformed;
    CHECK(body.try_to_mesh(deformed) == FBF_OK && deformed.vertex_count() == 162);
    // A grab: its id, a move, its force, its release.
    int id = -1, count = 0;
    fbf::Vec3 force{{0.0, 0.0, 0.0}};
    CHECK(copy.try_grab({1.0, 0.0, 0.0}, 0.4, id) == FBF_OK && id >= 0);
    CHECK(copy.try_move_grab(id, {0.05, 0.0, 0.0}) == FBF_OK && copy.try_step(1) == FBF_OK);
    CHECK(copy.try_get_grab_force(id, force) == FBF_OK && force[0] > 0.0);
    CHECK(copy.try_get_grab_vertices(id, {}, {}, count) == FBF_OK && count > 0);
    CHECK(copy.try_release_grab(id) == FBF_OK);
    CHECK(copy.try_release_grab(id) == FBF_E_INVALID_ARGUMENT && copy.last_error()[0] != '\0');
#ifdef FBF_TEST_USE_THROWING
    body.step(1); // not declared without exceptions: must not compile
#endif
    std::printf("test_hpp_noexcept: %d checks, %d failed\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
