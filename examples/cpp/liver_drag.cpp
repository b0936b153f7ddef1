// liver_drag: what a game engine does with fiberfluid, through the C++ wrapper
// (include/fiberfluid.hpp). SOFA's liver2.obj (1170 vertices) hangs by its top 10 % (y is up
// in SOFA's files) under gravity; the lowest vertex is grabbed (fixed where it hangs) and
// dragged sideways over 30 frames, one increment per frame, as a mouse or a haptic device
// would. Each frame writes the positions into the engine's float vertex buffer and reads the
// reaction at the grabbed vertex: the force to send back to the haptic device.
// Usage: liver_drag [output folder, default out] [mesh, default ../shared/meshes/liver2.obj].
// Prints the grabbed vertex's position and reaction every 5 frames; writes
// liver_drag.obj (the last frame's shape).
#include <fiberfluid.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

constexpr int frames = 30;

// The vertices within 10 % of the height below the highest one, and the lowest vertex.
struct Scene {
    std::vector<int> top;
    int lowest = 0;
    double height = 0.0;
};

Scene make_scene(const fbf::Mesh &mesh)
{
    Scene s;
    double lo = mesh.vertex(0)[1], hi = lo;
    for (int i = 0; i < mesh.vertex_count(); i++) {
        const double y = mesh.vertex(i)[1];
        if (y < lo) lo = y, s.lowest = i;
        if (y > hi) hi = y;
    }
    for (int i = 0; i < mesh.vertex_count(); i++)
        if (mesh.vertex(i)[1] >= hi - 0.1 * (hi - lo)) s.top.push_back(i);
    s.height = hi - lo;
    return s;
}

} // namespace

int main(int argc, char **argv)
{
    const std::string dir = argc > 1 ? argv[1] : "out";
    const std::string path = argc > 2 ? argv[2] : "../shared/meshes/liver2.obj";
    try {
        const fbf::Mesh mesh = fbf::Mesh::load_obj(path);
        const Scene scene = make_scene(mesh);

        // The material of examples/liver.c; concave, so the fibers that leave it are culled.
        fbf::Body body = fbf::BodyDef(mesh).young(30.0).surface_tension(3.0).density(1.0)
                             .cull_concave().build();
        body.fix_many(scene.top);
        body.set_acceleration({0.0, -10.0, 0.0});
        body.step(4); // settle under gravity (and factor) before the drag
        std::printf("liver2 (fiberfluid %s): %d vertices, %d triangles, %zu fixed; settled: "
                    "P = %.6g, volume %.6g (rest %.6g)\n",
                    fbf::version_string(), body.vertex_count(), body.triangle_count(),
                    scene.top.size(), body.pressure(), body.volume(), body.rest_volume());

        // Grab the lowest vertex where it hangs now: a fix, then a moving support.
        const int grab = scene.lowest;
        body.fix(grab);
        std::vector<double> u = body.displacements();
        const fbf::Vec3 held = {u[3 * grab], u[3 * grab + 1], u[3 * grab + 2]};

        std::vector<float> vertex_buffer(3 * static_cast<std::size_t>(body.vertex_count()));
        std::vector<double> reactions(vertex_buffer.size());
        for (int k = 0; k < frames; k++) {
            const double pull = 0.04 * scene.height * (k + 1) / frames; // sideways, along x
            body.set_displacement(grab, {held[0] + pull, held[1], held[2]});
            body.step(1);
            body.get_positions(vertex_buffer); // what the renderer uploads
            body.get_reactions(reactions);     // what the haptic device pushes back
            if ((k + 1) % 5 == 0) {
                const float *x = &vertex_buffer[3 * static_cast<std::size_t>(grab)];
                const double *r = &reactions[3 * static_cast<std::size_t>(grab)];
                std::printf("frame %2d: vertex %d at (%.5f, %.5f, %.5f), reaction (%.5f, %.5f, "
                            "%.5f), P = %.6g\n",
                            k + 1, grab, x[0], x[1], x[2], r[0], r[1], r[2], body.pressure());
            }
        }
        const fbf_step_stats stats = body.stats();
        std::printf("last frame: %d increment(s), %d volume iteration(s), %d column solve(s)\n",
                    stats.increments, stats.volume_iterations, stats.column_solves);

        std::filesystem::create_directories(dir);
        body.to_mesh().save_obj(dir + "/liver_drag.obj");
        std::printf("wrote %s/liver_drag.obj\n", dir.c_str());
    } catch (const fbf::Error &e) {
        std::fprintf(stderr, "liver_drag: %s (%s)\n", e.what(), e.status_string());
        return 1;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "liver_drag: %s\n", e.what());
        return 1;
    }
    return 0;
}
