/*
 * fiberfluid.hpp: a header-only C++17 wrapper over the C ABI of <fiberfluid.h> (since 0.5.0).
 *
 * It adds no behaviour: every call is one call of the C API (or a few, for the conveniences),
 * so a program gets the same bits through either (tests/cpp/test_hpp.cpp checks it). What it
 * adds is ownership, sizes and errors:
 *
 * - Ownership. fbf::Mesh (an fbf_mesh), fbf::Body (an fbf_body *) and fbf::Tool (a tool id on a
 *   body) free what they hold in their destructors. All three are move-only; a moved-from
 *   object is empty (a Mesh without vertices; a Body or Tool whose calls fail with
 *   FBF_E_INVALID_ARGUMENT and whose getters return 0, NaN or nothing). Body::clone() is the explicit copy. get() / c_mesh() give the C handle for calls
 *   the wrapper does not cover; release() hands it over to C.
 * - Sizes. Buffers are fbf::span<T> (C++17 has no std::span): a pointer and a count, made
 *   implicitly from a std::vector, a std::array or a C array. A buffer shorter than the call
 *   needs (3N doubles for positions, N for fixed axes, ...) is refused with
 *   FBF_E_INVALID_ARGUMENT before the C call, where C would have written past its end.
 * - Errors: two forms of every call that can fail.
 *     body.step(10);                          // throws fbf::Error on failure
 *     fbf_status st = body.try_step(10);      // never throws: the status, message in
 *                                             // body.last_error()
 *   fbf::Error derives from std::runtime_error; status() is the fbf_status and what() the
 *   library's message (fbf_body_get_last_error, or the error buffer of FBF_ERROR_SIZE bytes of
 *   fbf_body_create_ex / fbf_mesh_load_obj; fbf_status_string when the library gave none, or
 *   the wrapper's own sentence for the checks it makes). Every try_ form is noexcept and
 *   [[nodiscard]], returns an fbf_status and passes its results through references
 *   (try_create(..., Body &out), try_clone(Body &out), ...), which a failure leaves as they
 *   were (a Body or Mesh is not emptied, a Tool keeps its tool); the failures that have no body to
 *   hold the message (create, load) write it into an optional fbf::ErrorText.
 *   The throwing forms (and the std::vector-returning getters, whose only report is an
 *   exception) are declared only when exceptions are on: when the compiler has them
 *   (__cpp_exceptions, or _CPPUNWIND for MSVC) and FBF_NO_EXCEPTIONS is not defined. An engine
 *   built with -fno-exceptions (or defining FBF_NO_EXCEPTIONS) sees only the try_ forms and the
 *   getters that cannot fail, so a call of a throwing one is a compile error, not an abort.
 *   FBF_HPP_EXCEPTIONS (1 or 0) says which was chosen. The wrapper allocates only in the
 *   std::vector getters and the throwing forms (the message of an fbf::Error); the try_ forms
 *   allocate nothing beyond what the C library does.
 * - Tools and the body's lifetime. A Tool belongs to the Body it was added to and follows it:
 *   moving the Body (move construction, move assignment, a Body returned from a function) keeps
 *   its tools working, since the fbf_body behind it does not move. Destroying the Body (or
 *   assigning another into it, or release()) detaches its live Tool objects: their id()
 *   becomes -1, their calls fail with FBF_E_INVALID_ARGUMENT, and their destructors do
 *   nothing (the tools themselves went with the fbf_body, or stay on a released one). A Tool's
 *   destructor, or remove(), removes the tool from the body (its contact forces are released
 *   over the next step, as fbf_body_remove_tool says); detach() leaves it on the body and
 *   empties the Tool. To track this, a Body keeps an intrusive list of its live Tool objects
 *   (two pointers in each Tool, no allocation). Like the body, none of this is thread-safe: a
 *   Body and its Tools are used from one thread at a time. Do not remove a Tool's id through
 *   the C API behind its back (ids are reused: its destructor would remove the new tool).
 * - Grabs are ids on the Body (grab(), move_grab(), release_grab(), grab_force()), not objects:
 *   a grab is a boundary condition, like a fix, and stays until released or the body goes.
 * - Meshes and defs. fbf_body_def is the C struct: fbf::BodyDef is a builder over it
 *   (fbf::BodyDef(mesh).young(3).surface_tension(1).build()), and Body(mesh, def) takes a C def
 *   and fills in the mesh's arrays. The positions and triangles are copied at create: the mesh
 *   only has to live until then. The def's allocator (and callbacks' user pointers) must
 *   outlive the body, as in C.
 *
 * Vectors of three are fbf::Vec3 (std::array<double, 3>), rotations fbf::Quat (x, y, z, w), so
 * that body.set_acceleration({0, -10, 0}) reads as it would in an engine. All indices are
 * 0-based, as in the host ABI.
 */
#ifndef FIBERFLUID_HPP
#define FIBERFLUID_HPP

#if !defined(__cplusplus) ||                                                                      \
    (__cplusplus < 201703L && !(defined(_MSVC_LANG) && _MSVC_LANG >= 201703L))
#error "fiberfluid.hpp needs C++17 (-std=c++17); C and older C++ use <fiberfluid.h>"
#endif

#include <fiberfluid.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#if (defined(__cpp_exceptions) || defined(_CPPUNWIND)) && !defined(FBF_NO_EXCEPTIONS)
#define FBF_HPP_EXCEPTIONS 1
#else
#define FBF_HPP_EXCEPTIONS 0
#endif

namespace fbf {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>; /* x, y, z, w (libccd's order, as fbf_tool_def.rotation) */

/* A view of count contiguous T: what std::span<T> is in C++20, reduced to what the wrapper
 * needs. It does not own its elements. */
template <class T> class span {
public:
    using element_type = T;
    using value_type = typename std::remove_cv<T>::type;
    using size_type = std::size_t;
    using pointer = T *;
    using reference = T &;
    using iterator = T *;

    constexpr span() noexcept : data_(nullptr), size_(0) {}
    constexpr span(T *data, std::size_t size) noexcept : data_(data), size_(size) {}
    template <std::size_t N> constexpr span(T (&a)[N]) noexcept : data_(a), size_(N) {}
    template <class U, std::size_t N,
              class = typename std::enable_if<std::is_convertible<U (*)[], T (*)[]>::value>::type>
    constexpr span(std::array<U, N> &a) noexcept : data_(a.data()), size_(N)
    {
    }
    template <class U, std::size_t N,
              class = typename std::enable_if<
                  std::is_convertible<const U (*)[], T (*)[]>::value>::type>
    constexpr span(const std::array<U, N> &a) noexcept : data_(a.data()), size_(N)
    {
    }
    template <class U, class A,
              class = typename std::enable_if<std::is_convertible<U (*)[], T (*)[]>::value>::type>
    span(std::vector<U, A> &v) noexcept : data_(v.data()), size_(v.size())
    {
    }
    template <class U, class A,
              class = typename std::enable_if<
                  std::is_convertible<const U (*)[], T (*)[]>::value>::type>
    span(const std::vector<U, A> &v) noexcept : data_(v.data()), size_(v.size())
    {
    }
    /* span<T> to span<const T>. */
    template <class U,
              class = typename std::enable_if<std::is_convertible<U (*)[], T (*)[]>::value>::type>
    constexpr span(const span<U> &s) noexcept : data_(s.data()), size_(s.size())
    {
    }

    constexpr T *data() const noexcept { return data_; }
    constexpr std::size_t size() const noexcept { return size_; }
    constexpr bool empty() const noexcept { return size_ == 0; }
    constexpr T &operator[](std::size_t i) const noexcept { return data_[i]; }
    constexpr T *begin() const noexcept { return data_; }
    constexpr T *end() const noexcept { return data_ + size_; }
    constexpr span subspan(std::size_t offset, std::size_t count) const noexcept
    {
        return span(data_ + offset, count);
    }

private:
    T *data_;
    std::size_t size_;
};

/* A message buffer of FBF_ERROR_SIZE bytes (never truncated, see fiberfluid.h) for the try_
 * forms that fail without a body to keep the message: create, load. */
struct ErrorText {
    char text[FBF_ERROR_SIZE] = {0};
    const char *c_str() const noexcept { return text; }
    bool empty() const noexcept { return text[0] == '\0'; }
};

namespace detail {
inline const char *message_or_status(const char *message, fbf_status status) noexcept
{
    return message && message[0] ? message : fbf_status_string(status);
}
inline int to_int(std::size_t n) noexcept
{
    return n > static_cast<std::size_t>(2147483647) ? -1 : static_cast<int>(n);
}
/* The elements of `stride` bytes whose first 12 bytes fit in `bytes` (0 for a zero stride: the
 * C call then names the stride). */
inline int strided_count(std::size_t bytes, std::size_t stride) noexcept
{
    if (stride == 0 || bytes < 12) return 0;
    return to_int((bytes - 12) / stride + 1);
}
} // namespace detail

/* The exception of the throwing forms (declared in both modes; thrown only with exceptions). */
class Error : public std::runtime_error {
public:
    Error(fbf_status status, const char *message)
        : std::runtime_error(detail::message_or_status(message, status)), status_(status)
    {
    }
    Error(fbf_status status, const std::string &message) : Error(status, message.c_str()) {}
    fbf_status status() const noexcept { return status_; }
    /* what(): the message. */
    const char *status_string() const noexcept { return fbf_status_string(status_); }

private:
    fbf_status status_;
};

#if FBF_HPP_EXCEPTIONS
namespace detail {
[[noreturn]] inline void raise(fbf_status status, const char *message)
{
    throw Error(status, message);
}
} // namespace detail
#endif

/* The version of the library linked (the header's is FBF_VERSION_STRING / _NUMBER). */
inline const char *version_string() noexcept { return fbf_version_string(); }
inline int version() noexcept { return fbf_version(); }
inline const char *status_string(fbf_status status) noexcept { return fbf_status_string(status); }

class Body;
class Tool;

/* ---------------------------------------------------------------------------------------------
 * fbf::Mesh: owns an fbf_mesh (positions 3N doubles, triangles 3F ints, 0-based).
 */
class Mesh {
public:
    Mesh() noexcept : m_() {}
    /* Takes ownership of a C mesh (it is zeroed). */
    static Mesh adopt(fbf_mesh &m) noexcept
    {
        Mesh r;
        r.m_ = m;
        std::memset(&m, 0, sizeof m);
        return r;
    }
    ~Mesh() { fbf_mesh_free(&m_); }
    Mesh(Mesh &&o) noexcept : m_(o.m_) { std::memset(&o.m_, 0, sizeof o.m_); }
    Mesh &operator=(Mesh &&o) noexcept
    {
        if (this != &o) {
            fbf_mesh_free(&m_);
            m_ = o.m_;
            std::memset(&o.m_, 0, sizeof o.m_);
        }
        return *this;
    }
    Mesh(const Mesh &) = delete;
    Mesh &operator=(const Mesh &) = delete;

    /* The non-throwing constructors: on failure out is left as it was. */
    [[nodiscard]] static fbf_status try_load_obj(const char *path, Mesh &out,
                                                 ErrorText *error = nullptr,
                                                 const fbf_allocator *allocator = nullptr) noexcept
    {
        fbf_mesh m;
        const fbf_status st = fbf_mesh_load_obj(path, allocator, &m, error ? error->text : nullptr,
                                                error ? sizeof error->text : 0);
        return into(out, st, m);
    }
    [[nodiscard]] static fbf_status try_icosphere(int subdivisions, double radius, Mesh &out,
                                                  const fbf_allocator *allocator = nullptr) noexcept
    {
        fbf_mesh m;
        return into(out, fbf_mesh_icosphere(subdivisions, radius, allocator, &m), m);
    }
    [[nodiscard]] static fbf_status try_octahedron(double radius, Mesh &out,
                                                   const fbf_allocator *allocator = nullptr)
        noexcept
    {
        fbf_mesh m;
        return into(out, fbf_mesh_octahedron(radius, allocator, &m), m);
    }
    [[nodiscard]] static fbf_status try_icosahedron(double radius, Mesh &out,
                                                    const fbf_allocator *allocator = nullptr)
        noexcept
    {
        fbf_mesh m;
        return into(out, fbf_mesh_icosahedron(radius, allocator, &m), m);
    }
    [[nodiscard]] static fbf_status try_torus(double major_radius, double minor_radius,
                                              int segments, int rings, Mesh &out,
                                              const fbf_allocator *allocator = nullptr) noexcept
    {
        fbf_mesh m;
        return into(out, fbf_mesh_torus(major_radius, minor_radius, segments, rings, allocator,
                                       &m), m);
    }
    [[nodiscard]] static fbf_status try_dome(int segments, int rings, double radius,
                                             double height, Mesh &out,
                                             const fbf_allocator *allocator = nullptr) noexcept
    {
        fbf_mesh m;
        return into(out, fbf_mesh_dome(segments, rings, radius, height, allocator, &m), m);
    }
    [[nodiscard]] fbf_status try_save_obj(const char *path) const noexcept
    {
        return fbf_mesh_save_obj(path, &m_);
    }

#if FBF_HPP_EXCEPTIONS
    static Mesh load_obj(const std::string &path, const fbf_allocator *allocator = nullptr)
    {
        Mesh m;
        ErrorText e;
        const fbf_status st = try_load_obj(path.c_str(), m, &e, allocator);
        if (st != FBF_OK) detail::raise(st, e.text);
        return m;
    }
    static Mesh icosphere(int subdivisions, double radius = 1.0,
                          const fbf_allocator *allocator = nullptr)
    {
        Mesh m;
        check(try_icosphere(subdivisions, radius, m, allocator), "fbf_mesh_icosphere");
        return m;
    }
    static Mesh octahedron(double radius = 1.0, const fbf_allocator *allocator = nullptr)
    {
        Mesh m;
        check(try_octahedron(radius, m, allocator), "fbf_mesh_octahedron");
        return m;
    }
    static Mesh icosahedron(double radius = 1.0, const fbf_allocator *allocator = nullptr)
    {
        Mesh m;
        check(try_icosahedron(radius, m, allocator), "fbf_mesh_icosahedron");
        return m;
    }
    static Mesh torus(double major_radius, double minor_radius, int segments, int rings,
                      const fbf_allocator *allocator = nullptr)
    {
        Mesh m;
        check(try_torus(major_radius, minor_radius, segments, rings, m, allocator),
              "fbf_mesh_torus");
        return m;
    }
    static Mesh dome(int segments, int rings, double radius, double height,
                     const fbf_allocator *allocator = nullptr)
    {
        Mesh m;
        check(try_dome(segments, rings, radius, height, m, allocator), "fbf_mesh_dome");
        return m;
    }
    void save_obj(const std::string &path) const
    {
        const fbf_status st = try_save_obj(path.c_str());
        if (st != FBF_OK)
            detail::raise(st,
                          ("fbf_mesh_save_obj: " + path + ": " + fbf_status_string(st)).c_str());
    }
#endif

    bool empty() const noexcept { return m_.vertex_count == 0; }
    explicit operator bool() const noexcept { return !empty(); }
    int vertex_count() const noexcept { return m_.vertex_count; }
    int triangle_count() const noexcept { return m_.triangle_count; }
    /* 3 * vertex_count doubles: x0 y0 z0 x1 ... (editable: the mesh owns them). */
    span<double> positions() noexcept
    {
        return span<double>(m_.positions, 3 * static_cast<std::size_t>(m_.vertex_count));
    }
    span<const double> positions() const noexcept
    {
        return span<const double>(m_.positions, 3 * static_cast<std::size_t>(m_.vertex_count));
    }
    /* 3 * triangle_count ints, 0-based, counter-clockwise seen from outside. */
    span<int> triangles() noexcept
    {
        return span<int>(m_.triangles, 3 * static_cast<std::size_t>(m_.triangle_count));
    }
    span<const int> triangles() const noexcept
    {
        return span<const int>(m_.triangles, 3 * static_cast<std::size_t>(m_.triangle_count));
    }
    /* Vertex i's position, i in 0 .. vertex_count() - 1 (not checked). */
    Vec3 vertex(int i) const noexcept
    {
        const double *p = m_.positions + 3 * static_cast<std::size_t>(i);
        return Vec3{{p[0], p[1], p[2]}};
    }
    const fbf_mesh &c_mesh() const noexcept { return m_; }
    fbf_mesh &c_mesh() noexcept { return m_; }
    /* Hands the arrays over (release them with fbf_mesh_free); the Mesh is empty after. */
    fbf_mesh release() noexcept
    {
        fbf_mesh r = m_;
        std::memset(&m_, 0, sizeof m_);
        return r;
    }

private:
    fbf_mesh m_;

    static fbf_status into(Mesh &out, fbf_status st, fbf_mesh &m) noexcept
    {
        if (st == FBF_OK) out = adopt(m);
        return st;
    }
#if FBF_HPP_EXCEPTIONS
    static void check(fbf_status st, const char *what)
    {
        if (st != FBF_OK)
            detail::raise(st, (std::string(what) + ": " + fbf_status_string(st)).c_str());
    }
#endif
    friend class Body;
};

/* ---------------------------------------------------------------------------------------------
 * fbf::BodyDef: a builder over fbf_body_def, starting from fbf_default_body_def(). The mesh's
 * arrays are pointed to, not copied, until the body is created.
 */
class BodyDef {
public:
    BodyDef() noexcept : def_(fbf_default_body_def()) {}
    explicit BodyDef(const Mesh &mesh) noexcept : BodyDef() { this->mesh(mesh); }
    explicit BodyDef(const fbf_body_def &def) noexcept : def_(def) {}

    BodyDef &mesh(const Mesh &m) noexcept { return mesh(m.c_mesh()); }
    BodyDef &mesh(const fbf_mesh &m) noexcept
    {
        def_.vertex_count = m.vertex_count;
        def_.positions = m.positions;
        def_.triangle_count = m.triangle_count;
        def_.triangles = m.triangles;
        return *this;
    }
    BodyDef &young(double y) noexcept { return young(y, y, y); }
    BodyDef &young(double x, double y, double z) noexcept
    {
        def_.young[0] = x, def_.young[1] = y, def_.young[2] = z;
        return *this;
    }
    BodyDef &surface_tension(double g) noexcept { return def_.surface_tension = g, *this; }
    BodyDef &density(double rho) noexcept { return def_.density = rho, *this; }
    BodyDef &mode(fbf_mode m) noexcept { return def_.mode = m, *this; }
    BodyDef &solver(fbf_solver s) noexcept { return def_.solver = s, *this; }
    BodyDef &bc(fbf_bc b) noexcept { return def_.bc = b, *this; }
    BodyDef &volume(fbf_volume v) noexcept { return def_.volume = v, *this; }
    BodyDef &stepping(fbf_stepping s) noexcept { return def_.stepping = s, *this; }
    BodyDef &allocator(const fbf_allocator *a) noexcept { return def_.allocator = a, *this; }
    BodyDef &young_law(fbf_young_law law, void *user) noexcept
    {
        def_.young_law = law, def_.young_law_user = user;
        return *this;
    }
    BodyDef &fixed_stiffness(double k) noexcept { return def_.fixed_stiffness = k, *this; }
    BodyDef &fiber_cutoff(double c) noexcept { return def_.fiber_cutoff = c, *this; }
    BodyDef &cull_concave(bool on = true) noexcept { return def_.cull_concave = on, *this; }
    BodyDef &recull_each_step(bool on = true) noexcept
    {
        return def_.recull_each_step = on, *this;
    }
    BodyDef &max_increments(int n) noexcept { return def_.max_increments = n, *this; }
    BodyDef &progress(int (*fn)(int, int, void *), void *user) noexcept
    {
        def_.progress = fn, def_.progress_user = user;
        return *this;
    }
    BodyDef &tolerance(double t) noexcept { return def_.tolerance = t, *this; }
    BodyDef &max_increment_displacement(double d) noexcept
    {
        return def_.max_increment_displacement = d, *this;
    }
    BodyDef &refactor_iterations(int n) noexcept { return def_.refactor_iterations = n, *this; }
    BodyDef &column_cache_bytes(std::size_t n) noexcept
    {
        return def_.column_cache_bytes = n, *this;
    }
    /* The model (since 0.6.0): FBF_MODEL_FIBERS (the default) or FBF_MODEL_ELASTIC with
     * elastic_modulus E and poisson_ratio (0.5 only; the library validates both at build). */
    BodyDef &model(fbf_model m) noexcept { return def_.model = m, *this; }
    BodyDef &elastic_modulus(double e) noexcept { return def_.elastic_modulus = e, *this; }
    BodyDef &poisson_ratio(double nu) noexcept { return def_.poisson_ratio = nu, *this; }

    const fbf_body_def &def() const noexcept { return def_; }
    fbf_body_def &def() noexcept { return def_; }
    operator const fbf_body_def &() const noexcept { return def_; }

    [[nodiscard]] inline fbf_status try_build(Body &out, ErrorText *error = nullptr) const noexcept;
#if FBF_HPP_EXCEPTIONS
    inline Body build() const;
#endif

private:
    fbf_body_def def_;
};

/* ---------------------------------------------------------------------------------------------
 * fbf::ToolDef: fbf_tool_def made by shape, then placed.
 *   body.add_tool(fbf::ToolDef::sphere(0.1).at({0, 1.2, 0}))
 */
class ToolDef {
public:
    ToolDef() noexcept : def_(fbf_default_tool_def()) {}
    explicit ToolDef(const fbf_tool_def &def) noexcept : def_(def) {}
    static ToolDef plane() noexcept { return ToolDef(); }
    static ToolDef box(double hx, double hy, double hz) noexcept
    {
        ToolDef t;
        t.def_.shape = FBF_TOOL_BOX;
        t.def_.half_extents[0] = hx, t.def_.half_extents[1] = hy, t.def_.half_extents[2] = hz;
        return t;
    }
    static ToolDef sphere(double radius) noexcept
    {
        ToolDef t;
        t.def_.shape = FBF_TOOL_SPHERE;
        t.def_.radius = radius;
        return t;
    }
    static ToolDef capsule(double radius, double half_length) noexcept
    {
        ToolDef t;
        t.def_.shape = FBF_TOOL_CAPSULE;
        t.def_.radius = radius, t.def_.half_length = half_length;
        return t;
    }
    static ToolDef cylinder(double radius, double half_length) noexcept
    {
        ToolDef t = capsule(radius, half_length);
        t.def_.shape = FBF_TOOL_CYLINDER;
        return t;
    }
    /* points: 3 * count doubles in the tool's frame, copied when the tool is added (the span
     * must stay valid until then). */
    static ToolDef hull(span<const double> points) noexcept
    {
        ToolDef t;
        t.def_.shape = FBF_TOOL_HULL;
        t.def_.points = points.data();
        t.def_.point_count = detail::to_int(points.size() / 3);
        return t;
    }
    static ToolDef support(fbf_support_fn fn, void *user, const Vec3 &center) noexcept
    {
        ToolDef t;
        t.def_.shape = FBF_TOOL_SUPPORT;
        t.def_.support = fn, t.def_.support_user = user;
        for (int d = 0; d < 3; d++) t.def_.center[d] = center[static_cast<std::size_t>(d)];
        return t;
    }
    ToolDef &at(const Vec3 &position) noexcept
    {
        for (int d = 0; d < 3; d++) def_.position[d] = position[static_cast<std::size_t>(d)];
        return *this;
    }
    ToolDef &rotation(const Quat &q) noexcept
    {
        for (int d = 0; d < 4; d++) def_.rotation[d] = q[static_cast<std::size_t>(d)];
        return *this;
    }
    ToolDef &friction(fbf_friction f) noexcept { return def_.friction = f, *this; }
    const fbf_tool_def &def() const noexcept { return def_; }
    fbf_tool_def &def() noexcept { return def_; }
    operator const fbf_tool_def &() const noexcept { return def_; }

private:
    fbf_tool_def def_;
};

/* ---------------------------------------------------------------------------------------------
 * fbf::Tool: a tool id on a body, removed on destruction (see the top of this file for how it
 * follows its Body).
 */
class Tool {
public:
    Tool() noexcept = default;
    ~Tool() { (void)try_remove(); }
    Tool(Tool &&o) noexcept { steal(o); }
    Tool &operator=(Tool &&o) noexcept
    {
        if (this != &o) {
            (void)try_remove();
            steal(o);
        }
        return *this;
    }
    Tool(const Tool &) = delete;
    Tool &operator=(const Tool &) = delete;

    /* -1 for an empty (default, moved-from, removed, detached) Tool. */
    int id() const noexcept { return id_; }
    bool empty() const noexcept { return owner_ == nullptr; }
    explicit operator bool() const noexcept { return !empty(); }
    /* The Body the tool is on (nullptr when empty). */
    Body *body() const noexcept { return owner_; }

    /* Target pose, reached over the next step (fbf_body_set_tool_pose). */
    [[nodiscard]] inline fbf_status try_set_pose(const Vec3 &position,
                                                 const Quat &rotation = Quat{{0, 0, 0, 1}})
        noexcept;
    [[nodiscard]] inline fbf_status try_contact(fbf_tool_contact &out) const noexcept;
    /* The body's net force on the tool and its torque about the tool's origin after the last
     * step (fbf_body_get_tool_force), and the pose it reached (fbf_body_get_tool_pose). */
    [[nodiscard]] inline fbf_status try_force(Vec3 &force, Vec3 *torque = nullptr) const noexcept;
    [[nodiscard]] inline fbf_status try_pose(Vec3 &position, Quat *rotation = nullptr) const
        noexcept;
    /* Removes the tool from its body now (its contact forces are released over the next step);
     * the Tool is empty after, also when the C call fails. An empty Tool: FBF_OK, nothing. */
    [[nodiscard]] inline fbf_status try_remove() noexcept;
    /* Leaves the tool on the body (still acting; its id stays valid in C) and empties the Tool. */
    inline int detach() noexcept;

#if FBF_HPP_EXCEPTIONS
    inline void set_pose(const Vec3 &position, const Quat &rotation = Quat{{0, 0, 0, 1}});
    inline fbf_tool_contact contact() const;
    inline Vec3 force() const;
    inline void remove();
#endif

private:
    Body *owner_ = nullptr;
    int id_ = -1;
    Tool *prev_ = nullptr, *next_ = nullptr; /* the owner's list of live tools */

    inline void steal(Tool &o) noexcept;
    inline void unlink() noexcept;
    friend class Body;
};

/* ---------------------------------------------------------------------------------------------
 * fbf::Body: owns an fbf_body.
 */
class Body {
public:
    Body() noexcept = default;
    ~Body() { destroy(); }
    Body(Body &&o) noexcept { steal(o); }
    Body &operator=(Body &&o) noexcept
    {
        if (this != &o) {
            destroy();
            steal(o);
        }
        return *this;
    }
    Body(const Body &) = delete;
    Body &operator=(const Body &) = delete;

    /* Takes ownership of a C body; release() gives it back (its Tool objects are detached). */
    static Body adopt(fbf_body *b) noexcept
    {
        Body r;
        r.b_ = b;
        return r;
    }
    fbf_body *release() noexcept
    {
        detach_tools();
        fbf_body *b = b_;
        b_ = nullptr;
        return b;
    }
    fbf_body *get() const noexcept { return b_; }
    bool empty() const noexcept { return b_ == nullptr; }
    explicit operator bool() const noexcept { return b_ != nullptr; }

    /* ---- creation ---- */
    [[nodiscard]] static fbf_status try_create(const fbf_body_def &def, Body &out,
                                               ErrorText *error = nullptr) noexcept
    {
        fbf_body *b = nullptr;
        const fbf_status st = fbf_body_create_ex(&def, &b, error ? error->text : nullptr,
                                                 error ? sizeof error->text : 0);
        if (st == FBF_OK) out = adopt(b);
        return st;
    }
    /* The def with the mesh's arrays filled in. */
    [[nodiscard]] static fbf_status try_create(const Mesh &mesh, fbf_body_def def, Body &out,
                                               ErrorText *error = nullptr) noexcept
    {
        return try_create(BodyDef(def).mesh(mesh).def(), out, error);
    }
    /* An engine's float positions and uint32 triangles (fbf_body_create_from_float): the
     * counts come from the spans (vertex i at byte i * vertex_stride of xyz, triangle t at byte
     * t * triangle_stride of triangles; strides in bytes, 12 when packed); def's positions,
     * triangles and counts are set here. The spans are read during the call only. */
    [[nodiscard]] static fbf_status try_create_from_float(
        fbf_body_def def, span<const float> xyz, span<const std::uint32_t> triangles, Body &out,
        ErrorText *error = nullptr, std::size_t vertex_stride = 3 * sizeof(float),
        std::size_t triangle_stride = 3 * sizeof(std::uint32_t)) noexcept
    {
        fbf_body *b = nullptr;
        def.positions = nullptr;
        def.triangles = nullptr;
        def.vertex_count = detail::strided_count(xyz.size() * sizeof(float), vertex_stride);
        def.triangle_count =
            detail::strided_count(triangles.size() * sizeof(std::uint32_t), triangle_stride);
        const fbf_status st = fbf_body_create_from_float(
            &def, xyz.data(), vertex_stride, triangles.data(), triangle_stride, &b,
            error ? error->text : nullptr, error ? sizeof error->text : 0);
        if (st == FBF_OK) out = adopt(b);
        return st;
    }
#if FBF_HPP_EXCEPTIONS
    static Body from_float(const fbf_body_def &def, span<const float> xyz,
                           span<const std::uint32_t> triangles,
                           std::size_t vertex_stride = 3 * sizeof(float),
                           std::size_t triangle_stride = 3 * sizeof(std::uint32_t))
    {
        Body b;
        ErrorText e;
        const fbf_status st =
            try_create_from_float(def, xyz, triangles, b, &e, vertex_stride, triangle_stride);
        if (st != FBF_OK) detail::raise(st, e.text);
        return b;
    }
#endif
    [[nodiscard]] fbf_status try_clone(Body &out) noexcept
    {
        fbf_body *c = nullptr;
        const fbf_status st = begin(fbf_body_clone(b_, &c));
        if (st == FBF_OK) out = adopt(c);
        return st;
    }
#if FBF_HPP_EXCEPTIONS
    explicit Body(const fbf_body_def &def)
    {
        ErrorText e;
        const fbf_status st = try_create(def, *this, &e);
        if (st != FBF_OK) detail::raise(st, e.text);
    }
    Body(const Mesh &mesh, const fbf_body_def &def) : Body(BodyDef(def).mesh(mesh).def()) {}
    Body clone()
    {
        Body c;
        check(try_clone(c));
        return c;
    }
#endif

    /* ---- supports and loads (each a target reached over the next step) ---- */
    [[nodiscard]] fbf_status try_fix(int vertex, unsigned axes = FBF_AXIS_ALL) noexcept
    {
        return begin(fbf_body_fix(b_, vertex, axes));
    }
    [[nodiscard]] fbf_status try_fix_many(span<const int> vertices,
                                          unsigned axes = FBF_AXIS_ALL) noexcept
    {
        const int n = detail::to_int(vertices.size());
        if (n < 0) return local(FBF_E_INVALID_ARGUMENT, "fbf::Body::fix_many: too many vertices");
        return begin(fbf_body_fix_many(b_, n, vertices.data(), axes));
    }
    [[nodiscard]] fbf_status try_set_acceleration(const Vec3 &a) noexcept
    {
        return begin(fbf_body_set_acceleration(b_, a.data()));
    }
    [[nodiscard]] fbf_status try_set_force(int vertex, const Vec3 &f) noexcept
    {
        return begin(fbf_body_set_force(b_, vertex, f.data()));
    }
    /* forces: 3 doubles per vertex listed. */
    [[nodiscard]] fbf_status try_set_forces(span<const int> vertices,
                                            span<const double> forces) noexcept
    {
        const int n = detail::to_int(vertices.size());
        if (n < 0 || forces.size() != 3 * vertices.size())
            return local(FBF_E_INVALID_ARGUMENT,
                         "fbf::Body::set_forces: forces must hold 3 doubles per vertex listed");
        return begin(fbf_body_set_forces(b_, n, vertices.data(), forces.data()));
    }
    [[nodiscard]] fbf_status try_clear_forces() noexcept
    {
        return begin(fbf_body_clear_forces(b_));
    }
    [[nodiscard]] fbf_status try_set_displacement(int vertex, const Vec3 &d) noexcept
    {
        return begin(fbf_body_set_displacement(b_, vertex, d.data()));
    }
    [[nodiscard]] fbf_status try_set_volume(double volume) noexcept
    {
        return begin(fbf_body_set_volume(b_, volume));
    }
    [[nodiscard]] fbf_status try_set_young(const Vec3 &young) noexcept
    {
        return begin(fbf_body_set_young(b_, young.data()));
    }
    [[nodiscard]] fbf_status try_set_young(double young) noexcept
    {
        return try_set_young(Vec3{{young, young, young}});
    }
    [[nodiscard]] fbf_status try_set_surface_tension(double gamma) noexcept
    {
        return begin(fbf_body_set_surface_tension(b_, gamma));
    }
    [[nodiscard]] fbf_status try_set_density(double density) noexcept
    {
        return begin(fbf_body_set_density(b_, density));
    }

    /* ---- solving ---- */
    [[nodiscard]] fbf_status try_step(int increments = 1) noexcept
    {
        return begin(fbf_body_step(b_, increments));
    }
    [[nodiscard]] fbf_status try_refactor() noexcept { return begin(fbf_body_refactor(b_)); }
    [[nodiscard]] fbf_status try_reset() noexcept { return begin(fbf_body_reset(b_)); }

    /* ---- tools ---- */
    [[nodiscard]] fbf_status try_add_tool(const fbf_tool_def &def, Tool &out) noexcept
    {
        int id = -1;
        const fbf_status st = begin(fbf_body_add_tool(b_, &def, &id));
        if (st == FBF_OK) {
            out = Tool(); /* removes the tool out held before, if any */
            attach(out, id);
        }
        return st;
    }

    /* ---- grabs (fbf_body_grab: a patch held and moved; its id, until release_grab) ---- */
    [[nodiscard]] fbf_status try_grab(const Vec3 &point, double radius, int &id,
                                      fbf_grab_falloff falloff = FBF_GRAB_SMOOTH) noexcept
    {
        return begin(fbf_body_grab_ex(b_, point.data(), radius, falloff, &id));
    }
    [[nodiscard]] fbf_status try_move_grab(int id, const Vec3 &displacement) noexcept
    {
        return begin(fbf_body_move_grab(b_, id, displacement.data()));
    }
    [[nodiscard]] fbf_status try_release_grab(int id) noexcept
    {
        return begin(fbf_body_release_grab(b_, id));
    }
    /* The force the grab exerts on the body (minus its vertices' reactions). */
    [[nodiscard]] fbf_status try_get_grab_force(int id, Vec3 &force) const noexcept
    {
        return begin(fbf_body_get_grab_force(b_, id, force.data()));
    }
    /* count: the grab's vertices; the first min(count, size) go to each non-empty span (both
     * non-empty: the shorter one's size counts for both). */
    [[nodiscard]] fbf_status try_get_grab_vertices(int id, span<int> vertices,
                                                   span<double> weights, int &count) const
        noexcept
    {
        std::size_t capacity = vertices.size() ? vertices.size() : weights.size();
        if (weights.size() && weights.size() < capacity) capacity = weights.size();
        const int cap = detail::to_int(capacity);
        if (cap < 0) return local(FBF_E_INVALID_ARGUMENT, "fbf::Body: too large a grab buffer");
        return begin(fbf_body_get_grab_vertices(b_, id, cap,
                                                vertices.size() ? vertices.data() : nullptr,
                                                weights.size() ? weights.data() : nullptr,
                                                &count));
    }

    /* ---- read-outs into the caller's buffers (3N doubles or floats, N or 3F ints) ---- */
    [[nodiscard]] fbf_status try_get_positions(span<double> xyz) const noexcept
    {
        return read(fbf_body_get_positions, xyz, 3);
    }
    [[nodiscard]] fbf_status try_get_positions(span<float> xyz) const noexcept
    {
        return read(fbf_body_get_positions_f, xyz, 3);
    }
    [[nodiscard]] fbf_status try_get_rest_positions(span<double> xyz) const noexcept
    {
        return read(fbf_body_get_rest_positions, xyz, 3);
    }
    [[nodiscard]] fbf_status try_get_displacements(span<double> xyz) const noexcept
    {
        return read(fbf_body_get_displacements, xyz, 3);
    }
    [[nodiscard]] fbf_status try_get_vertex_areas(span<double> xyz) const noexcept
    {
        return read(fbf_body_get_vertex_areas, xyz, 3);
    }
    /* Area-weighted unit vertex normals of the current shape (fbf_body_get_normals, _f). */
    [[nodiscard]] fbf_status try_get_normals(span<double> xyz) const noexcept
    {
        return read(fbf_body_get_normals, xyz, 3);
    }
    [[nodiscard]] fbf_status try_get_normals(span<float> xyz) const noexcept
    {
        return read(fbf_body_get_normals_f, xyz, 3);
    }
    [[nodiscard]] fbf_status try_get_reactions(span<double> xyz) const noexcept
    {
        return read(fbf_body_get_reactions, xyz, 3);
    }
    [[nodiscard]] fbf_status try_get_contact_forces(span<double> xyz) const noexcept
    {
        return read(fbf_body_get_contact_forces, xyz, 3);
    }
    /* N entries of FBF_AXIS_* bits. */
    [[nodiscard]] fbf_status try_get_fixed(span<unsigned> axes) const noexcept
    {
        return read(fbf_body_get_fixed, axes, 1);
    }
    /* 3F ints. */
    [[nodiscard]] fbf_status try_get_triangles(span<int> tri) const noexcept
    {
        if (tri.size() < 3 * static_cast<std::size_t>(triangle_count()))
            return local(FBF_E_INVALID_ARGUMENT,
                         "fbf::Body: the buffer for triangles is shorter than 3F ints");
        return begin(fbf_body_get_triangles(b_, tri.data()));
    }
    [[nodiscard]] fbf_status try_get_stats(fbf_step_stats &out) const noexcept
    {
        return begin(fbf_body_get_stats(b_, &out));
    }
    [[nodiscard]] fbf_status try_get_timings(fbf_timings &out) const noexcept
    {
        return begin(fbf_body_get_timings(b_, &out));
    }
    [[nodiscard]] fbf_status try_to_mesh(Mesh &out, const fbf_allocator *allocator = nullptr) const
        noexcept
    {
        fbf_mesh m;
        const fbf_status st = begin(fbf_body_to_mesh(b_, allocator, &m));
        if (st == FBF_OK) out = Mesh::adopt(m);
        return st;
    }

    /* ---- values that cannot fail (0 / NaN for an empty Body) ---- */
    int vertex_count() const noexcept { return fbf_body_get_vertex_count(b_); }
    int triangle_count() const noexcept { return fbf_body_get_triangle_count(b_); }
    long long fiber_count() const noexcept { return fbf_body_get_fiber_count(b_); }
    std::uint64_t state_hash() const noexcept { return fbf_body_get_state_hash(b_); }
    double pressure() const noexcept { return fbf_body_get_pressure(b_); }
    double volume() const noexcept { return fbf_body_get_volume(b_); }
    double rest_volume() const noexcept { return fbf_body_get_rest_volume(b_); }
    /* The FBF_AXIS_* bits fixed on a vertex (0: free, or out of range). */
    unsigned is_fixed(int vertex) const noexcept
    {
        return static_cast<unsigned>(fbf_body_get_fixed_axes(b_, vertex));
    }
    /* The message of the last failed call through this Body ("" after a success). Never NULL. */
    const char *last_error() const noexcept
    {
        if (local_error_) return local_error_;
        if (!b_) return "fbf::Body: empty (default-constructed, moved from or released)";
        return fbf_body_get_last_error(b_);
    }

#if FBF_HPP_EXCEPTIONS
    void fix(int vertex, unsigned axes = FBF_AXIS_ALL) { check(try_fix(vertex, axes)); }
    void fix_many(span<const int> vertices, unsigned axes = FBF_AXIS_ALL)
    {
        check(try_fix_many(vertices, axes));
    }
    void set_acceleration(const Vec3 &a) { check(try_set_acceleration(a)); }
    void set_force(int vertex, const Vec3 &f) { check(try_set_force(vertex, f)); }
    void set_forces(span<const int> vertices, span<const double> forces)
    {
        check(try_set_forces(vertices, forces));
    }
    void clear_forces() { check(try_clear_forces()); }
    void set_displacement(int vertex, const Vec3 &d) { check(try_set_displacement(vertex, d)); }
    void set_volume(double volume) { check(try_set_volume(volume)); }
    void set_young(const Vec3 &young) { check(try_set_young(young)); }
    void set_young(double young) { check(try_set_young(young)); }
    void set_surface_tension(double gamma) { check(try_set_surface_tension(gamma)); }
    void set_density(double density) { check(try_set_density(density)); }
    void step(int increments = 1) { check(try_step(increments)); }
    void refactor() { check(try_refactor()); }
    void reset() { check(try_reset()); }
    Tool add_tool(const fbf_tool_def &def)
    {
        Tool t;
        check(try_add_tool(def, t));
        return t;
    }

    int grab(const Vec3 &point, double radius, fbf_grab_falloff falloff = FBF_GRAB_SMOOTH)
    {
        int id = -1;
        check(try_grab(point, radius, id, falloff));
        return id;
    }
    void move_grab(int id, const Vec3 &displacement) { check(try_move_grab(id, displacement)); }
    void release_grab(int id) { check(try_release_grab(id)); }
    Vec3 grab_force(int id) const
    {
        Vec3 f{{0.0, 0.0, 0.0}};
        check(try_get_grab_force(id, f));
        return f;
    }
    /* The grab's vertices (ascending) and, into *weights when given, their weights. */
    std::vector<int> grab_vertices(int id, std::vector<double> *weights = nullptr) const
    {
        int count = 0;
        check(try_get_grab_vertices(id, span<int>(), span<double>(), count));
        std::vector<int> v(static_cast<std::size_t>(count));
        std::vector<double> w(weights ? v.size() : 0);
        check(try_get_grab_vertices(id, v, w, count));
        if (weights) *weights = std::move(w);
        return v;
    }

    void get_positions(span<double> xyz) const { check(try_get_positions(xyz)); }
    void get_positions(span<float> xyz) const { check(try_get_positions(xyz)); }
    void get_rest_positions(span<double> xyz) const { check(try_get_rest_positions(xyz)); }
    void get_displacements(span<double> xyz) const { check(try_get_displacements(xyz)); }
    void get_vertex_areas(span<double> xyz) const { check(try_get_vertex_areas(xyz)); }
    void get_normals(span<double> xyz) const { check(try_get_normals(xyz)); }
    void get_normals(span<float> xyz) const { check(try_get_normals(xyz)); }
    void get_reactions(span<double> xyz) const { check(try_get_reactions(xyz)); }
    void get_contact_forces(span<double> xyz) const { check(try_get_contact_forces(xyz)); }
    void get_fixed(span<unsigned> axes) const { check(try_get_fixed(axes)); }
    void get_triangles(span<int> tri) const { check(try_get_triangles(tri)); }

    std::vector<double> positions() const { return vec<double>(&Body::try_get_positions, 3); }
    std::vector<float> positions_f() const { return vec<float>(&Body::try_get_positions, 3); }
    std::vector<double> rest_positions() const
    {
        return vec<double>(&Body::try_get_rest_positions, 3);
    }
    std::vector<double> displacements() const
    {
        return vec<double>(&Body::try_get_displacements, 3);
    }
    std::vector<double> vertex_areas() const
    {
        return vec<double>(&Body::try_get_vertex_areas, 3);
    }
    std::vector<double> normals() const { return vec<double>(&Body::try_get_normals, 3); }
    std::vector<float> normals_f() const { return vec<float>(&Body::try_get_normals, 3); }
    std::vector<double> reactions() const { return vec<double>(&Body::try_get_reactions, 3); }
    std::vector<double> contact_forces() const
    {
        return vec<double>(&Body::try_get_contact_forces, 3);
    }
    std::vector<unsigned> fixed() const { return vec<unsigned>(&Body::try_get_fixed, 1); }
    std::vector<int> triangles() const
    {
        std::vector<int> t(3 * static_cast<std::size_t>(triangle_count()));
        check(try_get_triangles(t));
        return t;
    }
    fbf_step_stats stats() const
    {
        fbf_step_stats s;
        check(try_get_stats(s));
        return s;
    }
    fbf_timings timings() const
    {
        fbf_timings t;
        check(try_get_timings(t));
        return t;
    }
    Mesh to_mesh(const fbf_allocator *allocator = nullptr) const
    {
        Mesh m;
        check(try_to_mesh(m, allocator));
        return m;
    }
#endif

private:
    fbf_body *b_ = nullptr;
    mutable const char *local_error_ = nullptr; /* the wrapper's own check that failed last */
    Tool *tools_ = nullptr;                     /* live Tool objects on this body */

    /* Every C call goes through begin(): the wrapper's message gives way to the library's. */
    fbf_status begin(fbf_status st) const noexcept
    {
        local_error_ = nullptr;
        return st;
    }
    fbf_status local(fbf_status st, const char *message) const noexcept
    {
        local_error_ = message;
        return st;
    }
    template <class T>
    fbf_status read(fbf_status (*fn)(const fbf_body *, T *), span<T> out,
                    std::size_t per_vertex) const noexcept
    {
        if (b_ && out.size() < per_vertex * static_cast<std::size_t>(vertex_count()))
            return local(FBF_E_INVALID_ARGUMENT,
                         per_vertex == 3 ? "fbf::Body: the buffer is shorter than 3N values "
                                           "(N = vertex_count())"
                                         : "fbf::Body: the buffer is shorter than N values "
                                           "(N = vertex_count())");
        return begin(fn(b_, out.data()));
    }
#if FBF_HPP_EXCEPTIONS
    void check(fbf_status st) const
    {
        if (st != FBF_OK) detail::raise(st, last_error());
    }
    template <class T>
    std::vector<T> vec(fbf_status (Body::*fn)(span<T>) const noexcept, std::size_t per) const
    {
        std::vector<T> v(per * static_cast<std::size_t>(vertex_count()));
        check((this->*fn)(v));
        return v;
    }
#endif

    void attach(Tool &t, int id) noexcept
    {
        t.owner_ = this;
        t.id_ = id;
        t.prev_ = nullptr;
        t.next_ = tools_;
        if (tools_) tools_->prev_ = &t;
        tools_ = &t;
    }
    void detach_tools() noexcept
    {
        Tool *t = tools_;
        while (t) {
            Tool *next = t->next_;
            t->owner_ = nullptr;
            t->id_ = -1;
            t->prev_ = t->next_ = nullptr;
            t = next;
        }
        tools_ = nullptr;
    }
    void destroy() noexcept
    {
        detach_tools();
        fbf_body_destroy(b_);
        b_ = nullptr;
        local_error_ = nullptr;
    }
    void steal(Body &o) noexcept
    {
        b_ = o.b_;
        local_error_ = o.local_error_;
        tools_ = o.tools_;
        for (Tool *t = tools_; t; t = t->next_) t->owner_ = this;
        o.b_ = nullptr;
        o.local_error_ = nullptr;
        o.tools_ = nullptr;
    }
    friend class Tool;
};

/* ---- BodyDef and Tool, now that Body is complete ---- */

inline fbf_status BodyDef::try_build(Body &out, ErrorText *error) const noexcept
{
    return Body::try_create(def_, out, error);
}
#if FBF_HPP_EXCEPTIONS
inline Body BodyDef::build() const { return Body(def_); }
#endif

inline void Tool::unlink() noexcept
{
    if (!owner_) return;
    if (prev_) prev_->next_ = next_;
    else owner_->tools_ = next_;
    if (next_) next_->prev_ = prev_;
    owner_ = nullptr;
    id_ = -1;
    prev_ = next_ = nullptr;
}

inline void Tool::steal(Tool &o) noexcept
{
    owner_ = o.owner_;
    id_ = o.id_;
    prev_ = o.prev_;
    next_ = o.next_;
    if (owner_) {
        if (prev_) prev_->next_ = this;
        else owner_->tools_ = this;
        if (next_) next_->prev_ = this;
    }
    o.owner_ = nullptr;
    o.id_ = -1;
    o.prev_ = o.next_ = nullptr;
}

inline fbf_status Tool::try_set_pose(const Vec3 &position, const Quat &rotation) noexcept
{
    if (!owner_) return FBF_E_INVALID_ARGUMENT;
    return owner_->begin(fbf_body_set_tool_pose(owner_->b_, id_, position.data(), rotation.data()));
}

inline fbf_status Tool::try_contact(fbf_tool_contact &out) const noexcept
{
    if (!owner_) return FBF_E_INVALID_ARGUMENT;
    const fbf_status st = fbf_body_get_tool_contact(owner_->b_, id_, &out);
    /* The C call, const, leaves no message of its own. */
    if (st != FBF_OK)
        return owner_->local(st, "fbf::Tool::contact: the tool is no longer on its body");
    return owner_->begin(st);
}

inline fbf_status Tool::try_remove() noexcept
{
    if (!owner_) return FBF_OK;
    const fbf_status st = owner_->begin(fbf_body_remove_tool(owner_->b_, id_));
    unlink();
    return st;
}

inline int Tool::detach() noexcept
{
    const int id = id_;
    unlink();
    return id;
}

inline fbf_status Tool::try_force(Vec3 &force, Vec3 *torque) const noexcept
{
    if (!owner_) return FBF_E_INVALID_ARGUMENT;
    return owner_->begin(fbf_body_get_tool_force(owner_->b_, id_, force.data(),
                                                 torque ? torque->data() : nullptr));
}

inline fbf_status Tool::try_pose(Vec3 &position, Quat *rotation) const noexcept
{
    if (!owner_) return FBF_E_INVALID_ARGUMENT;
    return owner_->begin(fbf_body_get_tool_pose(owner_->b_, id_, position.data(),
                                                rotation ? rotation->data() : nullptr));
}

/* ---------------------------------------------------------------------------------------------
 * fbf::Haptic: owns an fbf_haptic (fiberfluid.h, "Haptics"). Destroy it before its Body; force()
 * from the device's thread, sync() from the frame's.
 */
class Haptic {
public:
    Haptic() noexcept = default;
    ~Haptic() { fbf_haptic_end(h_); }
    Haptic(Haptic &&o) noexcept : h_(o.h_), body_(o.body_) { o.h_ = nullptr, o.body_ = nullptr; }
    Haptic &operator=(Haptic &&o) noexcept
    {
        if (this != &o) {
            fbf_haptic_end(h_);
            h_ = o.h_, body_ = o.body_;
            o.h_ = nullptr, o.body_ = nullptr;
        }
        return *this;
    }
    Haptic(const Haptic &) = delete;
    Haptic &operator=(const Haptic &) = delete;

    /* fbf_body_haptic_begin on the tool's body. */
    [[nodiscard]] static fbf_status try_begin(const Tool &tool, Haptic &out) noexcept
    {
        fbf_haptic *h = nullptr;
        if (tool.empty()) return FBF_E_INVALID_ARGUMENT;
        const fbf_status st = fbf_body_haptic_begin(tool.body()->get(), tool.id(), &h);
        if (st == FBF_OK) {
            out = Haptic();
            out.h_ = h, out.body_ = tool.body()->get();
        }
        return st;
    }
    /* The device's tick (fbf_haptic_force); rotation nullptr: the sync's. */
    [[nodiscard]] fbf_status try_force(const Vec3 &position, const Quat *rotation, Vec3 &force,
                                       Vec3 *torque = nullptr) noexcept
    {
        return fbf_haptic_force(h_, position.data(), rotation ? rotation->data() : nullptr,
                                force.data(), torque ? torque->data() : nullptr);
    }
    /* The frame's call (fbf_haptic_sync); a failure's message is the body's. */
    [[nodiscard]] fbf_status try_sync() noexcept { return fbf_haptic_sync(h_); }
    fbf_haptic_info info() const noexcept
    {
        fbf_haptic_info i{};
        (void)fbf_haptic_get_info(h_, &i);
        return i;
    }
    fbf_haptic *get() const noexcept { return h_; }
    bool empty() const noexcept { return h_ == nullptr; }

#if FBF_HPP_EXCEPTIONS
    static Haptic begin(const Tool &tool)
    {
        Haptic h;
        const fbf_status st = try_begin(tool, h);
        if (st != FBF_OK)
            detail::raise(st, tool.body() ? fbf_body_get_last_error(tool.body()->get())
                                          : "fbf::Haptic: the tool is empty");
        return h;
    }
    Vec3 force(const Vec3 &position, const Quat *rotation = nullptr, Vec3 *torque = nullptr)
    {
        Vec3 f{};
        const fbf_status st = try_force(position, rotation, f, torque);
        if (st != FBF_OK) detail::raise(st, "fbf_haptic_force: a bad pose or an empty Haptic");
        return f;
    }
    void sync()
    {
        const fbf_status st = try_sync();
        if (st != FBF_OK) detail::raise(st, body_ ? fbf_body_get_last_error(body_) : "");
    }
#endif

private:
    fbf_haptic *h_ = nullptr;
    const fbf_body *body_ = nullptr;
};

#if FBF_HPP_EXCEPTIONS
namespace detail {
inline void tool_check(const Tool &t, fbf_status st)
{
    if (st == FBF_OK) return;
    raise(st, t.body() ? t.body()->last_error() : "fbf::Tool: empty (removed, detached, moved "
                                                   "from, or its Body was destroyed)");
}
} // namespace detail
inline void Tool::set_pose(const Vec3 &position, const Quat &rotation)
{
    detail::tool_check(*this, try_set_pose(position, rotation));
}
inline fbf_tool_contact Tool::contact() const
{
    fbf_tool_contact c;
    detail::tool_check(*this, try_contact(c));
    return c;
}
inline Vec3 Tool::force() const
{
    Vec3 f{};
    detail::tool_check(*this, try_force(f));
    return f;
}
inline void Tool::remove()
{
    Body *owner = owner_;
    const fbf_status st = try_remove();
    if (st != FBF_OK) detail::raise(st, owner ? owner->last_error() : "");
}
#endif

} // namespace fbf

#endif /* FIBERFLUID_HPP */
