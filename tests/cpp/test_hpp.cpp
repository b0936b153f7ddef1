// Tests of include/fiberfluid.hpp (make test-cpp):
// - the drag of examples/cpp/liver_drag.cpp run through the C API and through the wrapper gives
//   bit-identical positions, displacements, reactions, pressure, volume, state hash, fixed axes
//   and saved OBJ files;
// - errors throw fbf::Error with the status and the library's message (a bad vertex index, an
//   open mesh, a missing file), and the try_ forms return the same status;
// - ownership: moves, clones, Tools that follow their Body, buffers that are too short.
// - the model fields (model, elastic_modulus, poisson_ratio): the def, the library's refusals,
//   and the elastic body bit for bit against the C API once the library has it.
// Plain C++ (no framework): prints one line per failed check and "N checks, M failed".
// Environment: FBF_MESHES, the folder of liver2.obj (default ../shared/meshes).
#include <fiberfluid.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iterator>
#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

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

// CHECK_THROWS(expr, status): expr throws fbf::Error with that status; the error is kept in
// `caught` (its message in caught_what) for further checks.
std::string caught_what;
fbf_status caught_status = FBF_OK;
#define CHECK_THROWS(expr, want)                                                               \
    do {                                                                                       \
        checks++;                                                                              \
        caught_what.clear();                                                                   \
        caught_status = FBF_OK;                                                                \
        bool threw_ = false;                                                                   \
        try {                                                                                  \
            expr;                                                                              \
        } catch (const fbf::Error &e_) {                                                       \
            threw_ = true;                                                                     \
            caught_what = e_.what();                                                           \
            caught_status = e_.status();                                                       \
        }                                                                                      \
        if (!threw_ || caught_status != (want)) {                                              \
            failures++;                                                                        \
            std::printf("FAIL %s:%d: %s should throw %s, %s (%s)\n", __FILE__, __LINE__,       \
                        #expr, fbf_status_string(want), threw_ ? "threw" : "did not throw",    \
                        threw_ ? fbf_status_string(caught_status) : "-");                      \
        }                                                                                      \
    } while (0)

fbf::span<double> span_none() { return fbf::span<double>(); }

template <class T> bool same_bits(const std::vector<T> &a, const std::vector<T> &b)
{
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

std::string file_text(const std::string &path)
{
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::string meshes()
{
    const char *m = std::getenv("FBF_MESHES");
    return m && *m ? m : "../shared/meshes";
}

std::string scratch(const char *name)
{
    const char *t = std::getenv("TMPDIR");
    return std::string(t && *t ? t : "/tmp") + "/fbf-test-hpp-" + std::to_string(std::rand()) +
           "-" + name;
}

// ---- the case: liver2 hanging by its top 10 %, its lowest vertex dragged sideways ----

constexpr int frames = 12;

struct Result {
    std::vector<double> positions, displacements, reactions, contact;
    std::vector<float> positions_f;
    std::vector<unsigned> fixed;
    std::vector<int> triangles;
    std::vector<double> pressures, volumes; // per frame
    std::vector<std::uint64_t> hashes;      // per frame
    std::string obj;                        // to_mesh + save_obj
    fbf_step_stats stats;
};

struct Scene {
    std::vector<int> top;
    int lowest = 0;
    double height = 0;
};

Scene scene_of(const fbf_mesh &m)
{
    Scene s;
    double lo = m.positions[1], hi = lo;
    for (int i = 0; i < m.vertex_count; i++) {
        const double y = m.positions[3 * i + 1];
        if (y < lo) lo = y, s.lowest = i;
        if (y > hi) hi = y;
    }
    for (int i = 0; i < m.vertex_count; i++)
        if (m.positions[3 * i + 1] >= hi - 0.1 * (hi - lo)) s.top.push_back(i);
    s.height = hi - lo;
    return s;
}

double pull(const Scene &s, int k) { return 0.04 * s.height * (k + 1) / frames; }

// Through the C API only.
bool run_c(const std::string &path, Result &r)
{
    fbf_mesh m;
    char error[FBF_ERROR_SIZE];
    if (fbf_mesh_load_obj(path.c_str(), nullptr, &m, error, sizeof error) != FBF_OK) {
        std::printf("load %s: %s\n", path.c_str(), error);
        return false;
    }
    const Scene s = scene_of(m);
    fbf_body_def def = fbf_default_body_def();
    def.vertex_count = m.vertex_count;
    def.positions = m.positions;
    def.triangle_count = m.triangle_count;
    def.triangles = m.triangles;
    def.young[0] = def.young[1] = def.young[2] = 30.0;
    def.surface_tension = 3.0;
    def.density = 1.0;
    def.cull_concave = 1;
    fbf_body *b = nullptr;
    if (fbf_body_create_ex(&def, &b, error, sizeof error) != FBF_OK) {
        std::printf("create: %s\n", error);
        fbf_mesh_free(&m);
        return false;
    }
    const double gravity[3] = {0.0, -10.0, 0.0};
    bool ok = fbf_body_fix_many(b, static_cast<int>(s.top.size()), s.top.data(), FBF_AXIS_ALL) ==
                  FBF_OK &&
              fbf_body_set_acceleration(b, gravity) == FBF_OK && fbf_body_step(b, 4) == FBF_OK &&
              fbf_body_fix(b, s.lowest, FBF_AXIS_ALL) == FBF_OK;
    const std::size_t n = static_cast<std::size_t>(m.vertex_count);
    std::vector<double> u(3 * n);
    ok = ok && fbf_body_get_displacements(b, u.data()) == FBF_OK;
    const double held[3] = {u[3 * s.lowest], u[3 * s.lowest + 1], u[3 * s.lowest + 2]};
    const int others[2] = {(s.lowest + 1) % m.vertex_count, (s.lowest + 7) % m.vertex_count};
    for (int k = 0; ok && k < frames; k++) {
        const double d[3] = {held[0] + pull(s, k), held[1], held[2]};
        const double f[6] = {0.001 * k, 0.0, 0.0, 0.0, 0.0, -0.001 * k};
        ok = fbf_body_set_displacement(b, s.lowest, d) == FBF_OK &&
             fbf_body_set_forces(b, 2, others, f) == FBF_OK && fbf_body_step(b, 1) == FBF_OK;
        if (k == frames / 2) ok = ok && fbf_body_set_density(b, 1.1) == FBF_OK;
        r.pressures.push_back(fbf_body_pressure(b));
        r.volumes.push_back(fbf_body_volume(b));
        r.hashes.push_back(fbf_body_state_hash(b));
    }
    ok = ok && fbf_body_clear_forces(b) == FBF_OK && fbf_body_step(b, 2) == FBF_OK;
    r.positions.resize(3 * n);
    r.positions_f.resize(3 * n);
    r.displacements.resize(3 * n);
    r.reactions.resize(3 * n);
    r.contact.resize(3 * n);
    r.fixed.resize(n);
    r.triangles.resize(3 * static_cast<std::size_t>(fbf_body_triangle_count(b)));
    ok = ok && fbf_body_get_positions(b, r.positions.data()) == FBF_OK &&
         fbf_body_get_positions_f(b, r.positions_f.data()) == FBF_OK &&
         fbf_body_get_displacements(b, r.displacements.data()) == FBF_OK &&
         fbf_body_get_reactions(b, r.reactions.data()) == FBF_OK &&
         fbf_body_get_contact_forces(b, r.contact.data()) == FBF_OK &&
         fbf_body_get_fixed(b, r.fixed.data()) == FBF_OK &&
         fbf_body_get_triangles(b, r.triangles.data()) == FBF_OK &&
         fbf_body_get_stats(b, &r.stats) == FBF_OK;
    if (!ok) std::printf("C run: %s\n", fbf_body_last_error(b));
    fbf_mesh out;
    const std::string obj = scratch("c.obj");
    if (ok && fbf_body_to_mesh(b, nullptr, &out) == FBF_OK) {
        ok = fbf_mesh_save_obj(obj.c_str(), &out) == FBF_OK;
        fbf_mesh_free(&out);
        r.obj = file_text(obj);
        std::remove(obj.c_str());
    } else {
        ok = false;
    }
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return ok;
}

// Through the wrapper only (throwing forms).
bool run_cpp(const std::string &path, Result &r)
{
    try {
        const fbf::Mesh mesh = fbf::Mesh::load_obj(path);
        const Scene s = scene_of(mesh.c_mesh());
        fbf::Body b = fbf::BodyDef(mesh).young(30.0).surface_tension(3.0).density(1.0)
                          .cull_concave().build();
        b.fix_many(s.top);
        b.set_acceleration({0.0, -10.0, 0.0});
        b.step(4);
        b.fix(s.lowest);
        const std::vector<double> u = b.displacements();
        const fbf::Vec3 held = {u[3 * s.lowest], u[3 * s.lowest + 1], u[3 * s.lowest + 2]};
        const std::array<int, 2> others = {(s.lowest + 1) % mesh.vertex_count(),
                                           (s.lowest + 7) % mesh.vertex_count()};
        for (int k = 0; k < frames; k++) {
            const std::array<double, 6> f = {0.001 * k, 0.0, 0.0, 0.0, 0.0, -0.001 * k};
            b.set_displacement(s.lowest, {held[0] + pull(s, k), held[1], held[2]});
            b.set_forces(others, f);
            b.step(); // one increment
            if (k == frames / 2) b.set_density(1.1);
            r.pressures.push_back(b.pressure());
            r.volumes.push_back(b.volume());
            r.hashes.push_back(b.state_hash());
        }
        b.clear_forces();
        b.step(2);
        r.positions = b.positions();
        r.positions_f = b.positions_f();
        r.displacements = b.displacements();
        r.reactions = b.reactions();
        r.contact = b.contact_forces();
        r.fixed = b.fixed();
        r.triangles = b.triangles();
        r.stats = b.stats();
        const std::string obj = scratch("cpp.obj");
        b.to_mesh().save_obj(obj);
        r.obj = file_text(obj);
        std::remove(obj.c_str());
        return true;
    } catch (const fbf::Error &e) {
        std::printf("C++ run: %s (%s)\n", e.what(), e.status_string());
        return false;
    }
}

void test_bit_identical()
{
    const std::string path = meshes() + "/liver2.obj";
    Result c, cpp;
    CHECK(run_c(path, c));
    CHECK(run_cpp(path, cpp));
    CHECK(!c.positions.empty());
    CHECK(same_bits(c.positions, cpp.positions));
    CHECK(same_bits(c.positions_f, cpp.positions_f));
    CHECK(same_bits(c.displacements, cpp.displacements));
    CHECK(same_bits(c.reactions, cpp.reactions));
    CHECK(same_bits(c.contact, cpp.contact));
    CHECK(same_bits(c.pressures, cpp.pressures));
    CHECK(same_bits(c.volumes, cpp.volumes));
    CHECK(c.hashes == cpp.hashes && c.hashes.size() == frames);
    CHECK(c.fixed == cpp.fixed);
    CHECK(c.triangles == cpp.triangles);
    CHECK(std::memcmp(&c.stats, &cpp.stats, sizeof c.stats) == 0);
    CHECK(!c.obj.empty() && c.obj == cpp.obj);
    // The drag moved something and the support pushed back.
    double reaction = 0.0;
    for (double x : c.reactions) reaction += std::fabs(x);
    CHECK(reaction > 0.0);
}

// A small body through the wrapper (a 162-vertex sphere hung by its cap).
fbf::Body sphere_body(const fbf::Mesh &mesh)
{
    fbf_body_def def = fbf_default_body_def();
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 1.0;
    fbf::Body b(mesh, def);
    for (int i = 0; i < mesh.vertex_count(); i++)
        if (mesh.vertex(i)[2] >= 0.8) b.fix(i);
    b.set_acceleration({0, 0, -0.5});
    return b;
}

void test_errors()
{
    const fbf::Mesh mesh = fbf::Mesh::icosphere(2);
    fbf::Body b = sphere_body(mesh);

    // A bad vertex index: the status and the library's message, in both forms.
    CHECK_THROWS(b.fix(mesh.vertex_count()), FBF_E_INVALID_ARGUMENT);
    CHECK(caught_what == fbf_body_last_error(b.get()));
    CHECK(!caught_what.empty());
    CHECK(b.try_fix(-1) == FBF_E_INVALID_ARGUMENT);
    CHECK(std::string(b.last_error()) == fbf_body_last_error(b.get()));
    CHECK_THROWS(b.set_force(100000, {1, 0, 0}), FBF_E_INVALID_ARGUMENT);
    CHECK(caught_what.find("100000") != std::string::npos);
    CHECK_THROWS(b.set_acceleration({NAN, 0, 0}), FBF_E_NOT_FINITE);
    CHECK_THROWS(b.step(0), FBF_E_INVALID_ARGUMENT);
    // A success clears the message, as in C.
    b.step(1);
    CHECK(std::string(b.last_error()).empty());

    // The wrapper's own checks: a buffer that is too short, forces that do not match.
    std::vector<double> small(5);
    CHECK_THROWS(b.get_positions(small), FBF_E_INVALID_ARGUMENT);
    CHECK(caught_what.find("3N") != std::string::npos);
    CHECK(b.try_get_positions(small) == FBF_E_INVALID_ARGUMENT);
    CHECK(std::string(b.last_error()) == caught_what);
    std::vector<unsigned> axes(static_cast<std::size_t>(mesh.vertex_count()) - 1);
    CHECK(b.try_get_fixed(axes) == FBF_E_INVALID_ARGUMENT);
    const std::vector<int> two = {0, 1};
    const std::vector<double> one_force = {1, 0, 0};
    CHECK_THROWS(b.set_forces(two, one_force), FBF_E_INVALID_ARGUMENT);
    // ... which the next C call's message replaces.
    CHECK(b.try_step(1) == FBF_OK && std::string(b.last_error()).empty());

    // An open mesh: the octahedron without its last triangle.
    fbf::Mesh open = fbf::Mesh::octahedron();
    fbf_mesh &om = open.c_mesh();
    om.triangle_count -= 1;
    fbf_body_def def = fbf_default_body_def();
    CHECK_THROWS(fbf::Body(open, def), FBF_E_BAD_MESH);
    {
        fbf_body_def cdef = fbf::BodyDef(open).def();
        fbf_body *cb = nullptr;
        char error[FBF_ERROR_SIZE];
        CHECK(fbf_body_create_ex(&cdef, &cb, error, sizeof error) == FBF_E_BAD_MESH);
        CHECK(cb == nullptr);
        CHECK(caught_what == error && !caught_what.empty());
    }
    fbf::Body held = sphere_body(mesh);
    fbf::ErrorText text;
    CHECK(fbf::Body::try_create(open, def, held, &text) == FBF_E_BAD_MESH);
    CHECK(caught_what == text.c_str());
    CHECK(!held.empty()); // a failed try_ leaves its out as it was
    CHECK_THROWS(fbf::BodyDef(open).build(), FBF_E_BAD_MESH);
    om.triangle_count += 1; // (so fbf_mesh_free sees the arrays as they were made)

    // Files: missing, and an OBJ that does not parse.
    CHECK_THROWS(fbf::Mesh::load_obj("/nonexistent/organ.obj"), FBF_E_IO);
    CHECK(!caught_what.empty());
    const std::string bad = scratch("bad.obj");
    {
        std::ofstream f(bad);
        f << "v 0 0 0\nv 1 0 zz\n";
    }
    CHECK_THROWS(fbf::Mesh::load_obj(bad), FBF_E_IO);
    CHECK(caught_what.find("line") != std::string::npos);
    std::remove(bad.c_str());
    CHECK_THROWS(mesh.save_obj("/nonexistent/dir/x.obj"), FBF_E_IO);
    CHECK_THROWS(fbf::Mesh::icosphere(-1), FBF_E_INVALID_ARGUMENT);
    CHECK_THROWS(fbf::Mesh::torus(1.0, 2.0, 8, 8), FBF_E_INVALID_ARGUMENT);

    // An empty Body: every call fails, getters give nothing.
    fbf::Body empty;
    CHECK_THROWS(empty.step(1), FBF_E_INVALID_ARGUMENT);
    CHECK(empty.try_fix(0) == FBF_E_INVALID_ARGUMENT);
    CHECK(empty.vertex_count() == 0 && std::isnan(empty.pressure()));
    CHECK(std::strlen(empty.last_error()) > 0);

    // fbf::Error is a std::runtime_error.
    try {
        b.fix(-5);
        CHECK(false);
    } catch (const std::runtime_error &e) {
        CHECK(std::string(e.what()) == fbf_body_last_error(b.get()));
    }
}

void test_meshes()
{
    CHECK(fbf::Mesh::icosphere(3).vertex_count() == 642);
    CHECK(fbf::Mesh::octahedron(2.0).vertex_count() == 6);
    CHECK(fbf::Mesh::icosahedron().triangle_count() == 20);
    CHECK(fbf::Mesh::torus(1.0, 0.3, 12, 6).vertex_count() == 72);
    CHECK(fbf::Mesh::dome(18, 6, 1.0, 0.5).vertex_count() == 200);

    fbf::Mesh a = fbf::Mesh::icosphere(1, 2.0);
    CHECK(a.positions().size() == 3u * 42u && a.triangles().size() == 3u * 80u);
    CHECK(std::fabs(a.vertex(5)[0] * a.vertex(5)[0] + a.vertex(5)[1] * a.vertex(5)[1] +
                    a.vertex(5)[2] * a.vertex(5)[2] - 4.0) < 1e-12);
    fbf::Mesh b = std::move(a);
    CHECK(a.empty() && a.positions().empty() && b.vertex_count() == 42);
    a = std::move(b);
    CHECK(b.empty() && a.vertex_count() == 42);

    // Saved and loaded again: the same mesh.
    const std::string path = scratch("ico.obj");
    a.save_obj(path);
    fbf::Mesh c = fbf::Mesh::load_obj(path);
    std::remove(path.c_str());
    CHECK(c.vertex_count() == 42 && c.triangle_count() == 80);
    CHECK(std::equal(c.triangles().begin(), c.triangles().end(), a.triangles().begin()));

    // to_mesh of a body at rest is its mesh; triangles() and get_triangles agree.
    fbf::Body body = sphere_body(a);
    fbf::Mesh rest = body.to_mesh();
    CHECK(rest.vertex_count() == 42 &&
          std::memcmp(rest.positions().data(), a.positions().data(), 42 * 3 * sizeof(double)) ==
              0);
    std::vector<int> tri(3 * 80);
    body.get_triangles(tri);
    CHECK(tri == body.triangles() &&
          std::equal(tri.begin(), tri.end(), a.triangles().begin()));
}

void test_bodies()
{
    const fbf::Mesh mesh = fbf::Mesh::icosphere(2);
    fbf::Body a = sphere_body(mesh);
    const std::vector<unsigned> fixed = a.fixed();
    int n_fixed = 0;
    for (int i = 0; i < mesh.vertex_count(); i++) {
        n_fixed += fixed[static_cast<std::size_t>(i)] == FBF_AXIS_ALL;
        CHECK(fixed[static_cast<std::size_t>(i)] == a.is_fixed(i));
    }
    CHECK(n_fixed > 0);

    // A clone steps as its original, bit for bit.
    fbf::Body c = a.clone();
    a.step(3);
    c.step(3);
    CHECK(a.state_hash() == c.state_hash() && same_bits(a.positions(), c.positions()));
    CHECK(a.stats().increments == 3);
    CHECK(a.timings().solve >= 0.0);

    // Moves: the body goes along, the moved-from one is empty.
    const std::uint64_t h = a.state_hash();
    fbf::Body m = std::move(a);
    CHECK(a.empty() && a.get() == nullptr && m.state_hash() == h);
    a = std::move(m);
    CHECK(m.empty() && a.state_hash() == h);

    // The material and volume setters, reset.
    a.set_young(6.0);
    a.set_surface_tension(0.5);
    a.set_volume(1.05 * a.rest_volume());
    a.refactor();
    a.step(2);
    CHECK(std::fabs(a.volume() / a.rest_volume() - 1.05) < 1e-9);
    a.reset();
    CHECK(same_bits(a.positions(), a.rest_positions()));
    std::vector<double> areas(3 * static_cast<std::size_t>(a.vertex_count()));
    a.get_vertex_areas(areas);
    CHECK(areas == a.vertex_areas());
    CHECK(a.fiber_count() == 162LL * 161 / 2);

    // adopt / release.
    fbf_body *raw = a.release();
    CHECK(a.empty() && raw != nullptr);
    fbf::Body back = fbf::Body::adopt(raw);
    CHECK(back.vertex_count() == 162);

    // try_clone into the body itself, failing, leaves it.
    fbf::Body none;
    CHECK(none.try_clone(back) == FBF_E_INVALID_ARGUMENT && back.vertex_count() == 162);
}

// fbf::Haptic: the tick at the synced pose is the tool's force after the sync's step; a tick
// elsewhere moves it; a bad pose throws; Tool::force and try_pose read the step's.
void test_haptic()
{
    const fbf::Mesh mesh = fbf::Mesh::icosphere(2);
    fbf::Body b = sphere_body(mesh);
    fbf::Tool t = b.add_tool(fbf::ToolDef::plane().at({0.0, 0.0, -1.3}));
    t.set_pose({0.0, 0.0, -0.85});
    b.step(1);
    fbf::Haptic h = fbf::Haptic::begin(t);
    CHECK(!h.empty());
    const fbf::Vec3 f = h.force({0.0, 0.0, -0.85});
    const fbf::Vec3 fs = t.force();
    CHECK(fs[2] < 0.0 && std::fabs(f[2] - fs[2]) <= 1e-9 * std::fabs(fs[2]));
    const fbf::Vec3 deeper = h.force({0.0, 0.0, -0.83});
    CHECK(deeper[2] < f[2] && h.info().active > 0 && h.info().exact);
    h.sync(); // to -0.83
    fbf::Vec3 pos{};
    CHECK(t.try_pose(pos) == FBF_OK && std::fabs(pos[2] + 0.83) < 1e-15);
    CHECK(std::fabs(t.force()[2] - deeper[2]) <= 1e-2 * std::fabs(deeper[2])); // second order
    const fbf::Vec3 bad{0.0, std::nan(""), 0.0};
    CHECK_THROWS(h.force(bad), FBF_E_NOT_FINITE);
    fbf::Haptic moved = std::move(h);
    CHECK(h.empty() && !moved.empty());
    fbf::Vec3 g{};
    CHECK(h.try_force({0.0, 0.0, -0.85}, nullptr, g) == FBF_E_INVALID_ARGUMENT);
}

void test_tools()
{
    const fbf::Mesh mesh = fbf::Mesh::icosphere(2);
    fbf::Body b = sphere_body(mesh);
    b.step(1);
    {
        fbf::Tool t = b.add_tool(fbf::ToolDef::sphere(0.3).at({0.0, 0.0, -1.5}));
        CHECK(t.id() >= 0 && t.body() == &b);
        t.set_pose({0.0, 0.0, -1.2});
        b.step(2);
        const fbf_tool_contact contact = t.contact();
        CHECK(contact.active_vertices > 0 && contact.force[2] < 0.0);
        std::vector<double> cf = b.contact_forces();
        double sum = 0.0;
        for (std::size_t i = 2; i < cf.size(); i += 3) sum += cf[i];
        CHECK(sum > 0.0);

        // A body with tools cannot be cloned (C says so; the wrapper passes it on).
        CHECK_THROWS(b.clone(), FBF_E_UNSUPPORTED);

        // The Body moves: its Tool follows.
        fbf::Body moved = std::move(b);
        CHECK(t.body() == &moved);
        t.set_pose({0.0, 0.0, -1.25});
        fbf::Tool t2 = std::move(t); // and the Tool moves
        CHECK(t.empty() && t.id() == -1 && t2.body() == &moved);
        CHECK(t.try_set_pose({0, 0, 0}) == FBF_E_INVALID_ARGUMENT);
        moved.step(1);
        CHECK(t2.contact().active_vertices > 0);
        b = std::move(moved);
        CHECK(t2.body() == &b);
    } // t2 removes its tool here
    CHECK_THROWS(b.clone(), FBF_E_UNSUPPORTED); // its forces are released by the next step
    b.step(1);
    fbf::Body c = b.clone();
    CHECK(c.vertex_count() == 162);

    // remove() explicitly, twice (the second does nothing), and a detached tool.
    fbf::Tool t = b.add_tool(fbf::ToolDef::plane().at({0, 0, -2}));
    t.remove();
    CHECK(t.empty());
    t.remove();
    fbf::Tool kept = b.add_tool(fbf::ToolDef::box(0.2, 0.2, 0.2).at({0, 0, -2}));
    const int id = kept.detach();
    CHECK(kept.empty() && id >= 0);
    fbf_tool_contact contact;
    CHECK(fbf_body_get_tool_contact(b.get(), id, &contact) == FBF_OK); // still on the body

    // The Body dies first: its Tools are detached, their destructors do nothing.
    fbf::Tool orphan;
    {
        fbf::Body d = std::move(c);
        orphan = d.add_tool(fbf::ToolDef::capsule(0.1, 0.2).at({0, 0, -3}));
        CHECK(orphan.body() == &d);
    }
    CHECK(orphan.empty() && orphan.id() == -1);
    CHECK(orphan.try_contact(contact) == FBF_E_INVALID_ARGUMENT);
    CHECK_THROWS(orphan.set_pose({0, 0, 0}), FBF_E_INVALID_ARGUMENT);

    // Assigning another body into one with tools detaches them too.
    fbf::Tool on_b = b.add_tool(fbf::ToolDef::cylinder(0.1, 0.2).at({0, 0, -3}));
    b = sphere_body(mesh);
    CHECK(on_b.empty());
    // A bad tool: the library's message.
    CHECK_THROWS(b.add_tool(fbf::ToolDef::sphere(-1.0)), FBF_E_INVALID_ARGUMENT);
    CHECK(caught_what == fbf_body_last_error(b.get()));
}

// Grabs: the wrapper's calls give the C API's bits (a C body and a C++ one grabbed, moved,
// stepped and released alike), its errors throw with the library's message.
void test_grabs()
{
    const fbf::Mesh mesh = fbf::Mesh::icosphere(2);
    fbf::Body b = sphere_body(mesh), c = sphere_body(mesh);
    const fbf::Vec3 side{{1.0, 0.0, 0.0}}, d{{0.05, 0.05, 0.0}};
    b.step(1);
    c.step(1);
    const int id = b.grab(side, 0.4, FBF_GRAB_RIGID);
    int cid = -1;
    CHECK(fbf_body_grab_ex(c.get(), side.data(), 0.4, FBF_GRAB_RIGID, &cid) == FBF_OK &&
          cid == id);
    b.move_grab(id, d);
    CHECK(fbf_body_move_grab(c.get(), cid, d.data()) == FBF_OK);
    b.step(2);
    c.step(2);
    CHECK(same_bits(b.positions(), c.positions()));
    const fbf::Vec3 f = b.grab_force(id);
    double cf[3];
    CHECK(fbf_body_get_grab_force(c.get(), cid, cf) == FBF_OK &&
          std::memcmp(f.data(), cf, sizeof cf) == 0 && f[0] > 0.0);
    std::vector<double> w;
    const std::vector<int> v = b.grab_vertices(id, &w);
    int count = 0;
    CHECK(fbf_body_get_grab_vertices(c.get(), cid, 0, nullptr, nullptr, &count) == FBF_OK);
    std::vector<int> cv(static_cast<std::size_t>(count));
    CHECK(fbf_body_get_grab_vertices(c.get(), cid, count, cv.data(), nullptr, &count) == FBF_OK);
    CHECK(v == cv && w.size() == v.size() && !v.empty() && w[0] == 1.0);
    CHECK(b.is_fixed(v[0]) == FBF_AXIS_ALL);
    CHECK(b.grab_vertices(id).size() == v.size());
    int shorter[1];
    CHECK(b.try_get_grab_vertices(id, shorter, span_none(), count) == FBF_OK &&
          count == static_cast<int>(v.size()) && shorter[0] == v[0]);
    b.release_grab(id);
    CHECK(fbf_body_release_grab(c.get(), cid) == FBF_OK);
    b.step(1);
    c.step(1);
    CHECK(same_bits(b.positions(), c.positions()) && b.state_hash() == c.state_hash());
    // Errors: the library's statuses and messages.
    CHECK_THROWS(b.move_grab(id, d), FBF_E_INVALID_ARGUMENT);
    CHECK(caught_what == fbf_body_get_last_error(b.get()));
    CHECK_THROWS(b.grab({5.0, 0.0, 0.0}, 0.1), FBF_E_INVALID_ARGUMENT);
    CHECK(caught_what.find("no vertex within radius") != std::string::npos);
    CHECK_THROWS(b.grab(side, -1.0), FBF_E_INVALID_ARGUMENT);
    CHECK_THROWS(b.grab_force(id), FBF_E_INVALID_ARGUMENT);
    fbf::Vec3 none{{0.0, 0.0, 0.0}};
    CHECK(b.try_get_grab_force(id, none) == FBF_E_INVALID_ARGUMENT);
    CHECK(b.try_release_grab(id) == FBF_E_INVALID_ARGUMENT);
}

} // namespace

// BodyDef's model, elastic_modulus and poisson_ratio: into the def, validated by the library,
// and (once the library has the elastic model) the same bits as the C API.
void test_models()
{
    const fbf::Mesh mesh = fbf::Mesh::icosphere(2);
    const fbf_body_def d0 = fbf::BodyDef(mesh).def();
    CHECK(d0.model == FBF_MODEL_FIBERS && d0.elastic_modulus == 1.0 && d0.poisson_ratio == 0.5);
    const fbf::BodyDef elastic =
        fbf::BodyDef(mesh).model(FBF_MODEL_ELASTIC).elastic_modulus(32.5).poisson_ratio(0.5);
    CHECK(elastic.def().model == FBF_MODEL_ELASTIC && elastic.def().elastic_modulus == 32.5);
    CHECK_THROWS(fbf::BodyDef(elastic).elastic_modulus(-2.0).build(), FBF_E_INVALID_ARGUMENT);
    CHECK(caught_what.find("elastic_modulus = -2: must be > 0") != std::string::npos);
    CHECK_THROWS(fbf::BodyDef(elastic).poisson_ratio(0.3).build(), FBF_E_UNSUPPORTED);
    CHECK(caught_what.find("poisson_ratio = 0.3") != std::string::npos);
    CHECK_THROWS(fbf::BodyDef(elastic).mode(FBF_MODE_NONLINEAR).build(), FBF_E_UNSUPPORTED);

    fbf::Body b;
    fbf::ErrorText text;
    const fbf_status st = elastic.try_build(b, &text);
    if (st == FBF_E_UNSUPPORTED && std::strstr(text.c_str(), "not in this build")) {
        std::printf("test_hpp: the elastic model's bits skipped (%s)\n", text.c_str());
        return;
    }
    CHECK(st == FBF_OK);
    if (st != FBF_OK) return;
    fbf_body_def cdef = elastic.def();
    fbf_body *c = nullptr;
    CHECK(fbf_body_create(&cdef, &c) == FBF_OK);
    const double g[3] = {0, 0, -1};
    for (int i = 0; i < mesh.vertex_count(); i++) {
        if (mesh.vertex(i)[2] < 0.8) continue;
        b.fix(i);
        CHECK(fbf_body_fix(c, i, FBF_AXIS_ALL) == FBF_OK);
    }
    b.set_acceleration({0, 0, -1});
    b.step(3);
    CHECK(fbf_body_set_acceleration(c, g) == FBF_OK && fbf_body_step(c, 3) == FBF_OK);
    std::vector<double> uc(3 * static_cast<std::size_t>(mesh.vertex_count()));
    CHECK(fbf_body_get_displacements(c, uc.data()) == FBF_OK);
    const std::vector<double> u = b.displacements();
    CHECK(same_bits(u, uc));
    CHECK(*std::max_element(u.begin(), u.end()) > 0 || *std::min_element(u.begin(), u.end()) < 0);
    fbf_body_destroy(c);
}

/* Issue 23: fbf::Body::from_float (an interleaved float vertex buffer, padded uint32 triangles)
 * makes the body the C call makes; normals() and normals_f() are fbf_body_get_normals'. */
static void test_float_input_and_normals()
{
    fbf::Mesh m = fbf::Mesh::icosphere(2, 1.0);
    const int nv = m.vertex_count(), nt = m.triangle_count();
    std::vector<float> vb(8 * static_cast<std::size_t>(nv), -7.0f); /* xyz, normal, uv */
    std::vector<std::uint32_t> ib(4 * static_cast<std::size_t>(nt), 0xdeadbeefu);
    for (int i = 0; i < nv; i++)
        for (int d = 0; d < 3; d++)
            vb[8 * i + d] = static_cast<float>(m.positions()[3 * i + d] * (1.0 + 0.01 * d));
    for (int t = 0; t < nt; t++)
        for (int c = 0; c < 3; c++)
            ib[4 * t + c] = static_cast<std::uint32_t>(m.c_mesh().triangles[3 * t + c]);
    fbf_body_def def = fbf_default_body_def();
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 3.0;
    fbf::Body b = fbf::Body::from_float(def, vb, ib, 32, 16);
    CHECK(b.vertex_count() == nv);
    fbf_body_def cdef = def;
    cdef.vertex_count = nv;
    cdef.triangle_count = nt;
    fbf_body *cb = nullptr;
    CHECK(fbf_body_create_from_float(&cdef, vb.data(), 32, ib.data(), 16, &cb, nullptr, 0) ==
          FBF_OK);
    CHECK(fbf_body_state_hash(cb) == fbf_body_state_hash(b.get()));
    std::vector<double> cn(3 * static_cast<std::size_t>(nv));
    std::vector<float> cnf(cn.size());
    CHECK(fbf_body_get_normals(cb, cn.data()) == FBF_OK);
    CHECK(fbf_body_get_normals_f(cb, cnf.data()) == FBF_OK);
    CHECK(same_bits(b.normals(), cn));
    CHECK(b.normals_f() == cnf);
    CHECK(std::fabs(b.normals()[0] * b.normals()[0] + b.normals()[1] * b.normals()[1] +
                    b.normals()[2] * b.normals()[2] - 1.0) < 1e-14);
    fbf_body_destroy(cb);
    std::vector<double> small(5);
    CHECK(b.try_get_normals(small) == FBF_E_INVALID_ARGUMENT);
    CHECK_THROWS(b.get_normals(small), FBF_E_INVALID_ARGUMENT);
    ib[4 * 3 + 1] = 0x80000000u; /* out of range, and past INT_MAX */
    fbf::Body bad;
    fbf::ErrorText e;
    CHECK(fbf::Body::try_create_from_float(def, vb, ib, bad, &e, 32, 16) == FBF_E_BAD_MESH);
    CHECK(bad.empty() && std::string(e.c_str()).find("triangle 3") != std::string::npos);
    CHECK_THROWS(fbf::Body::from_float(def, vb, ib, 32, 16), FBF_E_BAD_MESH);
    CHECK(fbf::Body::try_create_from_float(def, vb, ib, bad, &e, 0, 16) == FBF_E_INVALID_ARGUMENT);
}

int main()
{
    std::srand(static_cast<unsigned>(std::time(nullptr)) ^ 0x5f3759dfu);
    CHECK(std::string(fbf::version_string()) == FBF_VERSION_STRING);
    CHECK(fbf::version() == FBF_VERSION_NUMBER);
    test_bit_identical();
    test_errors();
    test_meshes();
    test_bodies();
    test_tools();
    test_haptic();
    test_grabs();
    test_models();
    test_float_input_and_normals();
    std::printf("test_hpp: %d checks, %d failed\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
