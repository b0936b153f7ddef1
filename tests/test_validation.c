/* Bad input at the host API: every rejected call returns the documented status, names what was
 * wrong (the index of the vertex, triangle or edge) and changes nothing. Create failures leave
 * *out NULL and leak nothing; failed calls on a body leave it bit-identical to a twin body that
 * never got the call (positions, pressure, and the result of the next successful step). */
#include "assembly.h"
#include "fiberfluid/paper.h"
#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * Helpers.
 */

/* Whether msg contains the decimal number value as a whole number (not part of a longer one). */
static int names_number(const char *msg, long value)
{
    char num[32];
    const char *p = msg;
    size_t len;
    snprintf(num, sizeof num, "%ld", value);
    len = strlen(num);
    while ((p = strstr(p, num)) != NULL) {
        int before_ok = p == msg || !((p[-1] >= '0' && p[-1] <= '9') || (value >= 0 && p[-1] == '-'));
        int after_ok = !(p[len] >= '0' && p[len] <= '9') && !(p[len] == '.');
        if (before_ok && after_ok) return 1;
        p++;
    }
    return 0;
}

#define expect_text(msg, key)                                                                  \
    ck_assert_msg(strstr((msg), (key)) != NULL, "message \"%s\" does not contain \"%s\"", (msg), \
                  (key))
#define expect_number(msg, value)                                                              \
    ck_assert_msg(names_number((msg), (value)), "message \"%s\" does not name %ld", (msg),      \
                  (long)(value))

/* A small mesh held by value so that a test can break one thing in it. */
enum { MAX_V = 64, MAX_T = 128 };
typedef struct test_mesh {
    int nv, nt;
    double pos[3 * MAX_V];
    int tri[3 * MAX_T];
} test_mesh;

static void from_mesh(test_mesh *t, const fbf_mesh *m)
{
    ck_assert_int_le(m->vertex_count, MAX_V);
    ck_assert_int_le(m->triangle_count, MAX_T);
    t->nv = m->vertex_count;
    t->nt = m->triangle_count;
    memcpy(t->pos, m->positions, 3 * (size_t)m->vertex_count * sizeof(double));
    memcpy(t->tri, m->triangles, 3 * (size_t)m->triangle_count * sizeof(int));
}

/* fbf_mesh_octahedron(1): vertices +x -x +y -y +z -z, triangles
 * {0 2 4} {2 1 4} {1 3 4} {3 0 4} {2 0 5} {1 2 5} {3 1 5} {0 3 5}. */
static void octahedron(test_mesh *t)
{
    fbf_mesh m;
    ck_assert_int_eq(fbf_mesh_octahedron(1.0, NULL, &m), FBF_OK);
    from_mesh(t, &m);
    fbf_mesh_free(&m);
    ck_assert_int_eq(t->nv, 6);
    ck_assert_int_eq(t->nt, 8);
}

static fbf_body_def def_of(const test_mesh *t)
{
    fbf_body_def def = fbf_default_body_def();
    def.vertex_count = t->nv;
    def.positions = t->pos;
    def.triangle_count = t->nt;
    def.triangles = t->tri;
    return def;
}

/* The smallest (lo, hi) edge of triangle k, as validate.c sorts edges. */
static void min_edge(const test_mesh *t, int k, int *lo, int *hi)
{
    int c;
    *lo = *hi = -1;
    for (c = 0; c < 3; c++) {
        int a = t->tri[3 * k + c], b = t->tri[3 * k + (c + 1) % 3];
        int l = a < b ? a : b, h = a < b ? b : a;
        if (*lo < 0 || l < *lo || (l == *lo && h < *hi)) {
            *lo = l;
            *hi = h;
        }
    }
}

static char sentinel_storage;
#define SENTINEL ((fbf_body *)(void *)&sentinel_storage)

/* Create must fail with `want`; *out NULL; the message contains key (and names number unless
 * number is NO_NUMBER); nothing the body's allocator gave is left allocated. Also checks that
 * fbf_body_create (no message) gives the same status. */
#define NO_NUMBER (-999999L)
static void expect_create_fails_(const fbf_body_def *def_in, fbf_status want, const char *key,
                                 long number, int line)
{
    char err[256];
    fbf_body *b = SENTINEL;
    fbf_status st;
    test_alloc state;
    fbf_allocator counting;
    fbf_body_def def;

    memset(&state, 0, sizeof state);
    counting = test_allocator(&state);
    memset(err, 'x', sizeof err);
    if (def_in) {
        def = *def_in;
        if (!def.allocator) def.allocator = &counting;
        st = fbf_body_create_ex(&def, &b, err, sizeof err);
    } else {
        st = fbf_body_create_ex(NULL, &b, err, sizeof err);
    }
    ck_assert_msg(st == want, "line %d: status %d (%s), want %d; message \"%s\"", line, (int)st,
                  fbf_status_string(st), (int)want, memchr(err, 0, sizeof err) ? err : "?");
    ck_assert_msg(b == NULL, "line %d: *out is not NULL after a failed create", line);
    ck_assert_msg(memchr(err, 0, sizeof err) != NULL, "line %d: message not terminated", line);
    ck_assert_msg(strstr(err, key) != NULL, "line %d: message \"%s\" does not contain \"%s\"",
                  line, err, key);
    if (number != NO_NUMBER)
        ck_assert_msg(names_number(err, number), "line %d: message \"%s\" does not name %ld",
                      line, err, number);
    ck_assert_msg(state.live == 0, "line %d: %ld blocks leaked", line, state.live);
    b = SENTINEL;
    ck_assert_int_eq(fbf_body_create(def_in ? &def : NULL, &b), want);
    ck_assert_ptr_null(b);
    ck_assert_int_eq(state.live, 0);
}
#define expect_create_fails(def, want, key, number)                                            \
    expect_create_fails_((def), (want), (key), (number), __LINE__)

static void expect_creates(const fbf_body_def *def)
{
    char err[256] = "untouched";
    fbf_body *b = NULL;
    ck_assert_msg(fbf_body_create_ex(def, &b, err, sizeof err) == FBF_OK, "create: \"%s\"", err);
    ck_assert_ptr_nonnull(b);
    ck_assert_str_eq(err, "");
    fbf_body_destroy(b);
}

/* ---------------------------------------------------------------------------------------------
 * Create: the arguments and the def.
 */

START_TEST(control_meshes_create)
{
    test_mesh t;
    fbf_body_def def;
    octahedron(&t);
    def = def_of(&t);
    expect_creates(&def);
    def.surface_tension = 0.0; /* the boundaries of the allowed ranges */
    def.density = 0.0;
    def.mode = FBF_MODE_NONLINEAR;
    expect_creates(&def);
}
END_TEST

START_TEST(null_def_and_null_out)
{
    test_mesh t;
    fbf_body_def def;
    char err[256];
    octahedron(&t);
    def = def_of(&t);
    expect_create_fails(NULL, FBF_E_INVALID_ARGUMENT, "def", NO_NUMBER);
    ck_assert_int_eq(fbf_body_create_ex(&def, NULL, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    expect_text(err, "out");
    ck_assert_int_eq(fbf_body_create(&def, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_create(NULL, NULL), FBF_E_INVALID_ARGUMENT);
}
END_TEST

/* The place that fails writes the message: a cutoff shorter than every fiber leaves vertex 0
 * without fibers, and the message says which vertex and which cutoff (not a guess from the def).
 * With culling on too, the cutoff is still what failed (it is counted first). */
START_TEST(cutoff_message_names_vertex_and_cutoff)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b = NULL;
    char err[256];
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    def = test_def_for_mesh(&m);
    def.fiber_cutoff = 1e-3;
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, err, sizeof err), FBF_E_BAD_MESH);
    ck_assert_msg(strstr(err, "vertex 0 ") && strstr(err, "fiber_cutoff 0.001"), "%s", err);
    ck_assert_ptr_null(strstr(err, "culling ("));
    def.cull_concave = 1;
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, err, sizeof err), FBF_E_BAD_MESH);
    ck_assert_msg(strstr(err, "fiber_cutoff 0.001)"), "%s", err);
    def.fiber_cutoff = 0.0; /* culling alone keeps every fiber of a convex sphere */
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, err, sizeof err), FBF_OK);
    ck_assert_str_eq(err, "");
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Culling that leaves a vertex without fibers: the counting names the vertex and the culling. */
START_TEST(culling_message_names_vertex)
{
    unsigned char none[8] = {0}; /* 36 bits for the octahedron's 6 x 6 pairs, all dropped */
    fbf_mesh m;
    fbf_paper p;
    char err[256];
    ck_assert_int_eq(fbf_mesh_octahedron(1.0, NULL, &m), FBF_OK);
    ck_assert_int_eq(fbf_paper_init_mesh(&p, m.vertex_count, m.positions, m.triangle_count,
                                         m.triangles, NULL), FBF_OK);
    p.Kept = none;
    ck_assert_int_eq(fbf__count_connections(&p, err, sizeof err), FBF_E_BAD_MESH);
    ck_assert_str_eq(err, "vertex 0 keeps no bulk fiber (concave culling): raise fiber_cutoff or "
                          "leave the culling off");
    ck_assert_int_eq(fbf_count_connections(&p), FBF_E_BAD_MESH); /* the paper's: no message */
    fbf_paper_free(&p);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(def_not_from_default)
{
    test_mesh t;
    fbf_body_def def;
    octahedron(&t);
    def = def_of(&t);
    def.struct_size = 0;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "fbf_default_body_def", NO_NUMBER);
    memset(&def, 0, sizeof def); /* a zeroed def with a good mesh in it */
    def.vertex_count = t.nv;
    def.positions = t.pos;
    def.triangle_count = t.nt;
    def.triangles = t.tri;
    def.young[0] = def.young[1] = def.young[2] = 1.0;
    def.fixed_stiffness = 1e9;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "fbf_default_body_def", NO_NUMBER);
}
END_TEST

START_TEST(bad_counts_and_null_arrays)
{
    test_mesh t;
    fbf_body_def def;
    octahedron(&t);
    def = def_of(&t);
    def.vertex_count = 0;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "vertex_count", 0);
    def.vertex_count = -1;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "vertex_count", -1);
    def.vertex_count = 3;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "vertex_count", 3);
    def = def_of(&t);
    def.triangle_count = 0;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "triangle_count", 0);
    def.triangle_count = -5;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "triangle_count", -5);
    def.triangle_count = 3;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "triangle_count", 3);
    def = def_of(&t);
    def.positions = NULL;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "positions", NO_NUMBER);
    def = def_of(&t);
    def.triangles = NULL;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "triangles", NO_NUMBER);
}
END_TEST

START_TEST(material_constants)
{
    test_mesh t;
    fbf_body_def def;
    int k;
    octahedron(&t);
    for (k = 0; k < 3; k++) {
        char key[32];
        snprintf(key, sizeof key, "young[%d]", k);
        def = def_of(&t);
        def.young[k] = 0.0;
        expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, key, NO_NUMBER);
        def.young[k] = -1.0;
        expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, key, NO_NUMBER);
        def.young[k] = NAN;
        expect_create_fails(&def, FBF_E_NOT_FINITE, "not finite", k);
        def.young[k] = INFINITY;
        expect_create_fails(&def, FBF_E_NOT_FINITE, "young", NO_NUMBER);
    }
    def = def_of(&t);
    def.surface_tension = -1e-12;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "surface_tension", NO_NUMBER);
    def.surface_tension = NAN; /* constant 3 of young x/y/z, surface_tension, density */
    expect_create_fails(&def, FBF_E_NOT_FINITE, "not finite", 3);
    def = def_of(&t);
    def.density = -1.0;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "density", NO_NUMBER);
    def.density = -INFINITY;
    expect_create_fails(&def, FBF_E_NOT_FINITE, "not finite", 4);
    def = def_of(&t);
    def.mode = (fbf_mode)2;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "mode", 2);
    def.mode = (fbf_mode)-1;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "mode", -1);
    def = def_of(&t);
    def.fixed_stiffness = 0.0;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "fixed_stiffness", NO_NUMBER);
    def.fixed_stiffness = -1e9;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "fixed_stiffness", NO_NUMBER);
    def.fixed_stiffness = NAN;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "fixed_stiffness", NO_NUMBER);
    def.fixed_stiffness = INFINITY;
    expect_create_fails(&def, FBF_E_INVALID_ARGUMENT, "fixed_stiffness", NO_NUMBER);
}
END_TEST

START_TEST(error_buffer_sizes)
{
    test_mesh t;
    fbf_body_def def;
    fbf_body *b = SENTINEL;
    char err[8];
    octahedron(&t);
    def = def_of(&t);
    def.vertex_count = 3;
    memset(err, 'x', sizeof err);
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(b);
    ck_assert_uint_eq(strlen(err), sizeof err - 1); /* truncated, terminated */
    memset(err, 'x', sizeof err);
    b = SENTINEL;
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, err, 0), FBF_E_INVALID_ARGUMENT); /* untouched */
    ck_assert_ptr_null(b);
    ck_assert_int_eq(err[0], 'x');
    b = SENTINEL;
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, NULL, 100), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(b);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Create: the mesh.
 */

START_TEST(triangle_index_out_of_range)
{
    test_mesh t;
    fbf_body_def def;
    octahedron(&t);
    t.tri[3 * 3 + 1] = -1;
    def = def_of(&t);
    expect_create_fails(&def, FBF_E_BAD_MESH, "triangle 3", -1);
    octahedron(&t);
    t.tri[3 * 5 + 2] = 6; /* N */
    expect_create_fails(&def, FBF_E_BAD_MESH, "triangle 5", 6);
    octahedron(&t);
    t.tri[3 * 7] = 0x7fffffff;
    expect_create_fails(&def, FBF_E_BAD_MESH, "triangle 7", 0x7fffffffL);
}
END_TEST

START_TEST(non_finite_coordinates)
{
    test_mesh t;
    fbf_body_def def;
    octahedron(&t);
    def = def_of(&t);
    t.pos[3 * 5] = NAN;
    expect_create_fails(&def, FBF_E_NOT_FINITE, "vertex 5", NO_NUMBER);
    octahedron(&t);
    t.pos[3 * 3 + 2] = INFINITY;
    expect_create_fails(&def, FBF_E_NOT_FINITE, "vertex 3", NO_NUMBER);
    octahedron(&t);
    t.pos[3 * 0 + 1] = -INFINITY;
    expect_create_fails(&def, FBF_E_NOT_FINITE, "vertex 0", NO_NUMBER);
}
END_TEST

/* A mesh whose extent would overflow or underflow the areas and the volume: refused with the
 * extent named, not as a zero-area triangle; the range's ends are accepted. */
START_TEST(mesh_extent_out_of_range)
{
    static const double scales[6] = {1e150, 1e-120, 1e60, 1e-60, 0.5e50, 1e-50};
    test_mesh t;
    fbf_body_def def;
    int s, k;
    for (s = 0; s < 6; s++) {
        octahedron(&t); /* extent 2 */
        def = def_of(&t);
        for (k = 0; k < 3 * t.nv; k++) t.pos[k] *= scales[s];
        if (s < 4) expect_create_fails(&def, FBF_E_BAD_MESH, "extent", NO_NUMBER);
        else expect_creates(&def);
    }
}
END_TEST

/* A closed tetrahedron A B C D whose edge AB is split by its midpoint M on one side only, closed
 * by the flat triangle 5 = (B, A, M). With M moved off the line AB the mesh is valid. */
static void split_tetrahedron(test_mesh *t, int flat)
{
    static const double pos[5][3] = {
        {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.5, 0, 0}};
    static const int tri[6][3] = {{0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 2, 4}, {4, 2, 1}, {1, 0, 4}};
    t->nv = 5;
    t->nt = 6;
    memcpy(t->pos, pos, sizeof pos);
    memcpy(t->tri, tri, sizeof tri);
    if (!flat) {
        t->pos[3 * 4 + 1] = -0.1;
        t->pos[3 * 4 + 2] = -0.1;
    }
}

START_TEST(zero_area_triangle)
{
    test_mesh t;
    fbf_body_def def;
    split_tetrahedron(&t, 0);
    def = def_of(&t);
    expect_creates(&def); /* the same mesh with M off the line: closed, oriented, valid */
    split_tetrahedron(&t, 1);
    expect_create_fails(&def, FBF_E_BAD_MESH, "triangle 5", NO_NUMBER);
    expect_create_fails(&def, FBF_E_BAD_MESH, "zero area", NO_NUMBER);
    /* A vertex moved onto another one collapses the triangles between them first. */
    octahedron(&t);
    def = def_of(&t);
    memcpy(t.pos + 3 * 4, t.pos + 3 * 2, 3 * sizeof(double)); /* +z onto +y: triangle 0 flat */
    expect_create_fails(&def, FBF_E_BAD_MESH, "triangle 0", NO_NUMBER);
}
END_TEST

START_TEST(triangle_repeats_a_vertex)
{
    test_mesh t;
    fbf_body_def def;
    octahedron(&t);
    def = def_of(&t);
    t.tri[3 * 3 + 2] = t.tri[3 * 3]; /* {3 0 3} */
    expect_create_fails(&def, FBF_E_BAD_MESH, "triangle 3", NO_NUMBER);
    expect_create_fails(&def, FBF_E_BAD_MESH, "repeats", NO_NUMBER);
}
END_TEST

START_TEST(repeated_triangle)
{
    test_mesh t;
    fbf_body_def def;
    octahedron(&t);
    def = def_of(&t);
    t.tri[3 * 7] = 3; /* triangle 7 becomes triangle 2 {1 3 4}, rotated */
    t.tri[3 * 7 + 1] = 4;
    t.tri[3 * 7 + 2] = 1;
    expect_create_fails(&def, FBF_E_BAD_MESH, "triangles 2 and 7", NO_NUMBER);
    t.tri[3 * 7] = 4; /* and flipped */
    t.tri[3 * 7 + 1] = 3;
    expect_create_fails(&def, FBF_E_BAD_MESH, "triangles 2 and 7", NO_NUMBER);
}
END_TEST

START_TEST(open_mesh)
{
    test_mesh t;
    fbf_body_def def;
    char key[32];
    int lo, hi, drop;
    for (drop = 0; drop < 8; drop += 7) {
        octahedron(&t);
        min_edge(&t, drop, &lo, &hi);
        memmove(t.tri + 3 * drop, t.tri + 3 * (drop + 1), 3 * (size_t)(7 - drop) * sizeof(int));
        t.nt = 7;
        def = def_of(&t);
        snprintf(key, sizeof key, "edge %d-%d", lo, hi);
        expect_create_fails(&def, FBF_E_BAD_MESH, key, NO_NUMBER);
        expect_create_fails(&def, FBF_E_BAD_MESH, "used by 1 triangle", NO_NUMBER);
    }
}
END_TEST

START_TEST(edge_used_by_three_triangles)
{
    test_mesh t;
    fbf_body_def def;
    octahedron(&t);
    t.tri[3 * 8] = 0; /* (+x, +y, -y): edges 0-2 and 0-3 get a third triangle */
    t.tri[3 * 8 + 1] = 2;
    t.tri[3 * 8 + 2] = 3;
    t.nt = 9;
    def = def_of(&t);
    expect_create_fails(&def, FBF_E_BAD_MESH, "edge 0-2", NO_NUMBER);
    expect_create_fails(&def, FBF_E_BAD_MESH, "used by 3 triangles", NO_NUMBER);
}
END_TEST

START_TEST(inconsistent_orientation)
{
    test_mesh t;
    fbf_body_def def;
    int swap;
    octahedron(&t);
    def = def_of(&t);
    swap = t.tri[1]; /* triangle 0 {0 2 4} -> {0 4 2}: runs 2->0 like triangle 4 {2 0 5} */
    t.tri[1] = t.tri[2];
    t.tri[2] = swap;
    expect_create_fails(&def, FBF_E_BAD_MESH, "edge 0-2", NO_NUMBER);
    expect_create_fails(&def, FBF_E_BAD_MESH, "triangles 0 and 4", NO_NUMBER);
    expect_create_fails(&def, FBF_E_BAD_MESH, "orientation", NO_NUMBER);
}
END_TEST

START_TEST(inward_orientation)
{
    test_mesh t;
    fbf_body_def def;
    int k;
    octahedron(&t);
    def = def_of(&t);
    for (k = 0; k < t.nt; k++) {
        int swap = t.tri[3 * k + 1];
        t.tri[3 * k + 1] = t.tri[3 * k + 2];
        t.tri[3 * k + 2] = swap;
    }
    expect_create_fails(&def, FBF_E_BAD_MESH, "volume", NO_NUMBER);
    expect_create_fails(&def, FBF_E_BAD_MESH, "-1.33333", NO_NUMBER);
}
END_TEST

START_TEST(unused_vertex)
{
    test_mesh t;
    fbf_body_def def;
    octahedron(&t);
    t.pos[3 * 6] = 3.0; /* vertex 6, outside, no triangle */
    t.pos[3 * 6 + 1] = 3.0;
    t.pos[3 * 6 + 2] = 3.0;
    t.nv = 7;
    def = def_of(&t);
    expect_create_fails(&def, FBF_E_BAD_MESH, "vertex 6", NO_NUMBER);
    expect_create_fails(&def, FBF_E_BAD_MESH, "no triangle", NO_NUMBER);
    t.pos[3 * 6] = t.pos[3 * 6 + 1] = t.pos[3 * 6 + 2] = 0.0; /* inside */
    expect_create_fails(&def, FBF_E_BAD_MESH, "vertex 6", NO_NUMBER);
}
END_TEST

START_TEST(two_vertices_at_one_place)
{
    /* Two octahedra touching at a point: A's +x (vertex 0) is B's -x (vertex 7). Each is closed
     * and outward, no triangle is flat: only the coincidence is wrong. */
    test_mesh t, b;
    fbf_body_def def;
    int k;
    octahedron(&t);
    octahedron(&b);
    for (k = 0; k < 6; k++) {
        t.pos[3 * (6 + k)] = b.pos[3 * k] + 2.0;
        t.pos[3 * (6 + k) + 1] = b.pos[3 * k + 1];
        t.pos[3 * (6 + k) + 2] = b.pos[3 * k + 2];
    }
    for (k = 0; k < 3 * 8; k++) t.tri[3 * 8 + k] = b.tri[k] + 6;
    t.nv = 12;
    t.nt = 16;
    ck_assert(memcmp(t.pos, t.pos + 3 * 7, 3 * sizeof(double)) == 0);
    def = def_of(&t);
    expect_create_fails(&def, FBF_E_BAD_MESH, "vertices 0 and 7", NO_NUMBER);
    expect_create_fails(&def, FBF_E_BAD_MESH, "same position", NO_NUMBER);
    t.pos[3 * 7] += 1e-11; /* 1e-11 apart, extent 4: closer than 1e-10 of it */
    expect_create_fails(&def, FBF_E_BAD_MESH, "vertices 0 and 7", NO_NUMBER);
    expect_create_fails(&def, FBF_E_BAD_MESH, "closer than", NO_NUMBER);
    t.pos[3 * 7] += 1e-6; /* 1e-6 apart: distinct */
    expect_creates(&def);
    t.pos[3 * 7] += 0.5; /* control: B moved apart at that vertex: valid */
    expect_creates(&def);
}
END_TEST

/* Every public mesh that is closed, oriented and uses all its vertices makes a body; liver.obj
 * (42 unused vertices) and stanford-bunny.obj (open, and unused vertices) do not. */
static fbf_status create_from_file(const char *name, char *err, size_t size)
{
    char path[1024];
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b = SENTINEL;
    test_alloc state;
    fbf_allocator counting;
    fbf_status st;
    memset(&state, 0, sizeof state);
    counting = test_allocator(&state);
    test_mesh_path(name, path, sizeof path);
    st = fbf_mesh_load_obj(path, NULL, &m, err, size);
    ck_assert_msg(st == FBF_OK, "%s: load: %s", path, err);
    def = test_def_for_mesh(&m);
    def.allocator = &counting;
    st = fbf_body_create_ex(&def, &b, err, size);
    if (st == FBF_OK) {
        ck_assert_ptr_nonnull(b);
        ck_assert_int_eq(fbf_body_vertex_count(b), m.vertex_count);
        ck_assert_double_gt(fbf_body_volume(b), 0.0);
    } else {
        ck_assert_ptr_null(b);
    }
    fbf_body_destroy(b);
    ck_assert_int_eq(state.live, 0);
    fbf_mesh_free(&m);
    return st;
}

START_TEST(public_meshes)
{
    static const char *const good[] = {"ball.obj",  "liver2.obj",  "liver-smooth.obj", "malleus.obj",
                                       "spot.obj",  "fandisk.obj", "cow.obj"};
    char err[256];
    size_t i;
    for (i = 0; i < sizeof good / sizeof good[0]; i++) {
        fbf_status st = create_from_file(good[i], err, sizeof err);
        ck_assert_msg(st == FBF_OK, "%s: %s: %s", good[i], fbf_status_string(st), err);
    }
    /* liver.obj: 1-based vertices 140..181 are unused, so 0-based 139 is the first. */
    ck_assert_int_eq(create_from_file("liver.obj", err, sizeof err), FBF_E_BAD_MESH);
    expect_text(err, "vertex 139");
    expect_text(err, "no triangle");
    /* stanford-bunny.obj: open (223 boundary edges) and 1113 unused vertices; validate.c checks
     * edges before unused vertices, so an edge used once is reported. */
    ck_assert_int_eq(create_from_file("stanford-bunny.obj", err, sizeof err), FBF_E_BAD_MESH);
    expect_text(err, "used by 1 triangle");
    {
        const char *e = strstr(err, "edge ");
        int lo = -1, hi = -1;
        ck_assert_msg(e && sscanf(e, "edge %d-%d", &lo, &hi) == 2, "no edge in \"%s\"", err);
        ck_assert_int_ge(lo, 0);
        ck_assert_int_lt(lo, hi);
        ck_assert_int_lt(hi, 35947);
    }
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Calls on a body: twins.
 */

typedef struct twins {
    fbf_mesh m;
    fbf_body *a, *b; /* a gets the bad call, b never does */
    int N;
    int low;    /* a free vertex (lowest z) */
    int x_only; /* fixed in x only */
    int top;    /* in the fixed cap */
} twins;

static fbf_body *small_body(const fbf_mesh *m, int fix_cap)
{
    fbf_body_def def = test_sphere_def(m, FBF_MODE_LINEAR);
    fbf_body *b = NULL;
    char err[256];
    ck_assert_msg(fbf_body_create_ex(&def, &b, err, sizeof err) == FBF_OK, "%s", err);
    if (fix_cap) ck_assert_int_eq(test_fix_z_at_least(b, m, 0.8 - 1e-9), FBF_OK);
    return b;
}

/* Both bodies: cap fixed, one vertex fixed in x, a first loaded step, then new targets. */
static void load_twin(fbf_body *b, const twins *t)
{
    const double g1[3] = {0, 0, -2}, g2[3] = {0.5, 0, -4}, f[3] = {0.1, 0, -0.2};
    const double d[3] = {0.01, 0, -0.02}, dx[3] = {0.005, 0, 0};
    ck_assert_int_eq(fbf_body_fix(b, t->x_only, FBF_AXIS_X), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g1), FBF_OK);
    ck_assert_int_eq(fbf_body_set_force(b, t->low, f), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g2), FBF_OK);
    ck_assert_int_eq(fbf_body_set_displacement(b, t->top, d), FBF_OK);
    ck_assert_int_eq(fbf_body_set_displacement(b, t->x_only, dx), FBF_OK);
    ck_assert_str_eq(fbf_body_last_error(b), "");
}

static void twins_make(twins *t)
{
    int i;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &t->m), FBF_OK);
    t->N = t->m.vertex_count;
    t->low = t->top = 0;
    for (i = 1; i < t->N; i++) {
        if (t->m.positions[3 * i + 2] < t->m.positions[3 * t->low + 2]) t->low = i;
        if (t->m.positions[3 * i + 2] > t->m.positions[3 * t->top + 2]) t->top = i;
    }
    t->x_only = -1;
    for (i = 0; i < t->N && t->x_only < 0; i++)
        if (fabs(t->m.positions[3 * i + 2]) < 0.3) t->x_only = i;
    ck_assert_int_ge(t->x_only, 0);
    t->a = small_body(&t->m, 1);
    t->b = small_body(&t->m, 1);
    load_twin(t->a, t);
    load_twin(t->b, t);
}

static void same_state(const twins *t)
{
    double pa[3 * 64], pb[3 * 64], qa, qb;
    ck_assert_int_le(t->N, 64);
    ck_assert_int_eq(fbf_body_get_positions(t->a, pa), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(t->b, pb), FBF_OK);
    ck_assert_msg(memcmp(pa, pb, 3 * (size_t)t->N * sizeof(double)) == 0, "positions differ");
    qa = fbf_body_pressure(t->a);
    qb = fbf_body_pressure(t->b);
    ck_assert_msg(memcmp(&qa, &qb, sizeof qa) == 0, "pressure %.17g vs %.17g", qa, qb);
}

/* After the bad call: same state, then the next step gives bit-identical results. */
static void twins_finish(twins *t)
{
    same_state(t);
    ck_assert_int_eq(fbf_body_step(t->a, 2), FBF_OK);
    ck_assert_int_eq(fbf_body_step(t->b, 2), FBF_OK);
    ck_assert_str_eq(fbf_body_last_error(t->a), "");
    same_state(t);
    fbf_body_destroy(t->a);
    fbf_body_destroy(t->b);
    fbf_mesh_free(&t->m);
}

/* One bad call on twin a: status, message with key (and number unless NO_NUMBER), nothing
 * changed. `call` and `number` are expressions that may use the locals `body` (twin a) and `t`
 * (the twins). */
#define BAD_CALL(want, key, number, call)                                                       \
    do {                                                                                       \
        twins t;                                                                               \
        fbf_body *body;                                                                        \
        fbf_status st_;                                                                        \
        twins_make(&t);                                                                        \
        body = t.a;                                                                            \
        st_ = (call);                                                                          \
        ck_assert_msg(st_ == (want), "%s: status %d, want %d (%s)", #call, (int)st_, (int)(want), \
                      fbf_body_last_error(body));                                              \
        expect_text(fbf_body_last_error(body), key);                                           \
        if ((long)(number) != NO_NUMBER) expect_number(fbf_body_last_error(body), number);      \
        twins_finish(&t);                                                                      \
    } while (0)

static const double nan3[3] = {NAN, 0, 0};
static const double inf3[3] = {0, INFINITY, 0};
static const double ninf3[3] = {0, 0, -INFINITY};
static const double ok3[3] = {0.01, 0.02, 0.03};

START_TEST(fix_bad_arguments)
{
    const int N = 42;
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "vertex", -1, fbf_body_fix(body, -1, FBF_AXIS_ALL));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "vertex", N, fbf_body_fix(body, N, FBF_AXIS_ALL));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "vertex", -1, fbf_body_fix(body, -1, 0));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "axis", 8, fbf_body_fix(body, 3, 8u));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "axis", 17, fbf_body_fix(body, 3, 16u | FBF_AXIS_X));
}
END_TEST

START_TEST(set_force_bad_arguments)
{
    const int N = 42;
    BAD_CALL(FBF_E_NOT_FINITE, "finite", 5, fbf_body_set_force(body, 5, nan3));
    BAD_CALL(FBF_E_NOT_FINITE, "finite", 5, fbf_body_set_force(body, 5, inf3));
    BAD_CALL(FBF_E_NOT_FINITE, "y = inf", 5, fbf_body_set_force(body, 5, inf3));
    BAD_CALL(FBF_E_NOT_FINITE, "vertex", 0, fbf_body_set_force(body, 0, ninf3));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "NULL", 7, fbf_body_set_force(body, 7, NULL));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "vertex", -1, fbf_body_set_force(body, -1, ok3));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "vertex", N, fbf_body_set_force(body, N, ok3));
}
END_TEST

START_TEST(set_acceleration_bad_arguments)
{
    /* the message names the component */
    BAD_CALL(FBF_E_NOT_FINITE, "acceleration x", NO_NUMBER, fbf_body_set_acceleration(body, nan3));
    BAD_CALL(FBF_E_NOT_FINITE, "acceleration y", NO_NUMBER, fbf_body_set_acceleration(body, inf3));
    BAD_CALL(FBF_E_NOT_FINITE, "finite", NO_NUMBER, fbf_body_set_acceleration(body, inf3));
    BAD_CALL(FBF_E_NOT_FINITE, "acceleration z", NO_NUMBER, fbf_body_set_acceleration(body, ninf3));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "NULL", NO_NUMBER, fbf_body_set_acceleration(body, NULL));
}
END_TEST

START_TEST(set_displacement_bad_arguments)
{
    const int N = 42;
    twins u;
    const double dz[3] = {0, 0, 0.01}, dxy[3] = {0.01, 0.01, 0}, dx[3] = {0.01, 0, 0};
    BAD_CALL(FBF_E_NOT_FINITE, "finite", 0, fbf_body_set_displacement(body, 0, nan3));
    BAD_CALL(FBF_E_NOT_FINITE, "vertex", 0, fbf_body_set_displacement(body, 0, inf3));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "NULL", 0, fbf_body_set_displacement(body, 0, NULL));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "vertex", -1, fbf_body_set_displacement(body, -1, dz));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "vertex", N, fbf_body_set_displacement(body, N, dz));
    /* Not fixed at all, and fixed in x only with a y component (t is BAD_CALL's twins). */
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "not fixed", t.low,
             fbf_body_set_displacement(body, t.low, dz));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "not fixed", t.x_only,
             fbf_body_set_displacement(body, t.x_only, dxy));
    /* Control: the x component alone is accepted on that vertex. */
    twins_make(&u);
    ck_assert_int_eq(fbf_body_set_displacement(u.a, u.x_only, dx), FBF_OK);
    ck_assert_int_eq(fbf_body_step(u.a, 1), FBF_OK);
    fbf_body_destroy(u.a);
    fbf_body_destroy(u.b);
    fbf_mesh_free(&u.m);
}
END_TEST

START_TEST(step_bad_increments)
{
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "increments", 0, fbf_body_step(body, 0));
    BAD_CALL(FBF_E_INVALID_ARGUMENT, "increments", -1, fbf_body_step(body, -1));
}
END_TEST

/* No fixed vertex: the system is singular. The failed step leaves the positions bit-identical,
 * says to fix vertices, and once they are fixed the next step works (and gives what a body that
 * was fixed all along gives). */
START_TEST(step_without_fixed_vertices)
{
    const double g[3] = {0, 0, -3};
    fbf_mesh m;
    fbf_body *a, *b;
    double before[3 * 64], after[3 * 64], pb[3 * 64], qa, qb;
    int N;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    N = m.vertex_count;
    a = small_body(&m, 0);
    b = small_body(&m, 1);
    ck_assert_int_eq(fbf_body_set_acceleration(a, g), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    fbf_body_get_positions(a, before);
    ck_assert_int_eq(fbf_body_step(a, 2), FBF_E_SINGULAR);
    expect_text(fbf_body_last_error(a), "fix");
    fbf_body_get_positions(a, after);
    ck_assert(memcmp(before, after, 3 * (size_t)N * sizeof(double)) == 0);
    ck_assert(memcmp(before, m.positions, 3 * (size_t)N * sizeof(double)) == 0);
    ck_assert_double_eq(fbf_body_pressure(a), 0.0);
    ck_assert_int_eq(fbf_body_step(a, 1), FBF_E_SINGULAR); /* still nothing fixed */
    ck_assert_int_eq(test_fix_z_at_least(a, &m, 0.8 - 1e-9), FBF_OK);
    ck_assert_int_eq(fbf_body_step(a, 2), FBF_OK);
    ck_assert_str_eq(fbf_body_last_error(a), "");
    ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
    fbf_body_get_positions(a, after);
    fbf_body_get_positions(b, pb);
    ck_assert(memcmp(after, pb, 3 * (size_t)N * sizeof(double)) == 0);
    qa = fbf_body_pressure(a);
    qb = fbf_body_pressure(b);
    ck_assert(memcmp(&qa, &qb, sizeof qa) == 0);
    fbf_body_destroy(a);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* The same on a deformed body whose fixes are all released: the singular step changes nothing.
 * Twin b releases and restores its fixes too, without the failed step in between. */
START_TEST(singular_step_on_deformed_body)
{
    twins t;
    double before[3 * 64], after[3 * 64], q0, q1;
    int i;
    twins_make(&t);
    ck_assert_int_eq(fbf_body_step(t.a, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_step(t.b, 1), FBF_OK);
    for (i = 0; i < t.N; i++) ck_assert_int_eq(fbf_body_fix(t.a, i, 0), FBF_OK);
    fbf_body_get_positions(t.a, before);
    q0 = fbf_body_pressure(t.a);
    ck_assert_int_eq(fbf_body_step(t.a, 3), FBF_E_SINGULAR);
    expect_text(fbf_body_last_error(t.a), "fix");
    fbf_body_get_positions(t.a, after);
    q1 = fbf_body_pressure(t.a);
    ck_assert(memcmp(before, after, 3 * (size_t)t.N * sizeof(double)) == 0);
    ck_assert(memcmp(&q0, &q1, sizeof q0) == 0);
    for (i = 0; i < t.N; i++) ck_assert_int_eq(fbf_body_fix(t.b, i, 0), FBF_OK);
    for (i = 0; i < t.N; i++) {
        unsigned axes = t.m.positions[3 * i + 2] >= 0.8 - 1e-9 ? FBF_AXIS_ALL
                        : i == t.x_only                        ? FBF_AXIS_X
                                                               : 0u;
        ck_assert_int_eq(fbf_body_fix(t.a, i, axes), FBF_OK);
        ck_assert_int_eq(fbf_body_fix(t.b, i, axes), FBF_OK);
    }
    twins_finish(&t);
}
END_TEST

/* Fixing an axis and freeing it again leaves the matrix as it was; only the (needless) refactor
 * happens. The next step must give what the untouched twin gives. */
START_TEST(fix_and_unfix_changes_nothing)
{
    twins t;
    twins_make(&t);
    ck_assert_int_eq(fbf_body_fix(t.a, t.low, FBF_AXIS_Y), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(t.a, t.low, 0), FBF_OK);
    twins_finish(&t);
}
END_TEST

START_TEST(null_body_and_null_outputs)
{
    fbf_mesh m;
    fbf_body *b;
    double xyz[3 * 64], before[3 * 64];
    float xyzf[3 * 64];
    fbf_timings tm;
    const char *e;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    b = small_body(&m, 1);
    fbf_body_get_positions(b, before);

    ck_assert_int_eq(fbf_body_get_positions(NULL, xyz), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_positions(b, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_positions_f(NULL, xyzf), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_positions_f(b, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_rest_positions(NULL, xyz), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_rest_positions(b, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_displacements(NULL, xyz), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_displacements(b, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_vertex_areas(NULL, xyz), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_vertex_areas(b, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_timings(NULL, &tm), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_timings(b, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_vertex_count(NULL), 0);
    ck_assert(isnan(fbf_body_pressure(NULL)));
    ck_assert(isnan(fbf_body_volume(NULL)));

    ck_assert_int_eq(fbf_body_fix(NULL, 0, FBF_AXIS_ALL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_set_acceleration(NULL, ok3), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_set_force(NULL, 0, ok3), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_set_displacement(NULL, 0, ok3), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_step(NULL, 1), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_reset(NULL), FBF_E_INVALID_ARGUMENT);
    fbf_body_destroy(NULL);
    e = fbf_body_last_error(NULL);
    ck_assert_ptr_nonnull(e);
    ck_assert_uint_gt(strlen(e), 0);

    /* The body is untouched and still works. */
    fbf_body_get_positions(b, xyz);
    ck_assert(memcmp(before, xyz, 3 * (size_t)m.vertex_count * sizeof(double)) == 0);
    ck_assert_str_eq(fbf_body_last_error(b), "");
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

Suite *validation_suite(void)
{
    Suite *s = suite_create("validation");
    TCase *c = tcase_create("create");
    TCase *m = tcase_create("mesh");
    TCase *b = tcase_create("body");
    tcase_add_test(c, control_meshes_create);
    tcase_add_test(c, null_def_and_null_out);
    tcase_add_test(c, def_not_from_default);
    tcase_add_test(c, cutoff_message_names_vertex_and_cutoff);
    tcase_add_test(c, culling_message_names_vertex);
    tcase_add_test(c, bad_counts_and_null_arrays);
    tcase_add_test(c, material_constants);
    tcase_add_test(c, error_buffer_sizes);
    tcase_add_test(m, triangle_index_out_of_range);
    tcase_add_test(m, non_finite_coordinates);
    tcase_add_test(m, mesh_extent_out_of_range);
    tcase_add_test(m, zero_area_triangle);
    tcase_add_test(m, triangle_repeats_a_vertex);
    tcase_add_test(m, repeated_triangle);
    tcase_add_test(m, open_mesh);
    tcase_add_test(m, edge_used_by_three_triangles);
    tcase_add_test(m, inconsistent_orientation);
    tcase_add_test(m, inward_orientation);
    tcase_add_test(m, unused_vertex);
    tcase_add_test(m, two_vertices_at_one_place);
    tcase_add_test(m, public_meshes);
    tcase_add_test(b, fix_bad_arguments);
    tcase_add_test(b, set_force_bad_arguments);
    tcase_add_test(b, set_acceleration_bad_arguments);
    tcase_add_test(b, set_displacement_bad_arguments);
    tcase_add_test(b, step_bad_increments);
    tcase_add_test(b, step_without_fixed_vertices);
    tcase_add_test(b, singular_step_on_deformed_body);
    tcase_add_test(b, fix_and_unfix_changes_nothing);
    tcase_add_test(b, null_body_and_null_outputs);
    tcase_set_timeout(m, 60);
    tcase_set_timeout(b, 60);
    suite_add_tcase(s, c);
    suite_add_tcase(s, m);
    suite_add_tcase(s, b);
    return s;
}
