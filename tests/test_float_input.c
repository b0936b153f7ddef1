/* Issue 23, item 4: a body from an engine's float positions and uint32 triangles
 * (fbf_body_create_from_float, strided), and the area-weighted vertex normals
 * (fbf_body_get_normals, _f). */
#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* An engine's interleaved vertex: position, normal, uv (32 bytes), and a padded index triple. */
typedef struct engine_vertex {
    float pos[3], normal[3], uv[2];
} engine_vertex;
typedef struct engine_tri {
    uint32_t v[3], material;
} engine_tri;

/* The icosphere(2) with each vertex moved by up to 2 % (irregular, so no two paths agree by
 * symmetry), as an engine's buffers, and the same values as the double mesh they round to. */
typedef struct engine_mesh {
    fbf_mesh m; /* positions: the floats' values as doubles */
    engine_vertex *vert;
    engine_tri *tri;
} engine_mesh;

static engine_mesh make_engine_mesh(void)
{
    engine_mesh e;
    unsigned long long seed = 23;
    int i, d;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &e.m), FBF_OK);
    e.vert = calloc((size_t)e.m.vertex_count, sizeof *e.vert);
    e.tri = calloc((size_t)e.m.triangle_count, sizeof *e.tri);
    ck_assert(e.vert && e.tri);
    for (i = 0; i < e.m.vertex_count; i++)
        for (d = 0; d < 3; d++) {
            double *x = &e.m.positions[3 * i + d];
            *x *= 1.0 + 0.02 * test_uniform(&seed);
            e.vert[i].pos[d] = (float)*x;
            e.vert[i].normal[d] = -7.0f; /* garbage between the positions: never read */
            *x = (double)e.vert[i].pos[d];
        }
    for (i = 0; i < e.m.triangle_count; i++) {
        for (d = 0; d < 3; d++) e.tri[i].v[d] = (uint32_t)e.m.triangles[3 * i + d];
        e.tri[i].material = 0xdeadbeefu;
    }
    return e;
}

static void free_engine_mesh(engine_mesh *e)
{
    fbf_mesh_free(&e->m);
    free(e->vert);
    free(e->tri);
}

static fbf_body_def float_def(const engine_mesh *e)
{
    fbf_body_def def = test_sphere_def(&e->m, FBF_MODE_NONLINEAR);
    def.positions = NULL;
    def.triangles = NULL;
    return def;
}

static fbf_status create_float(const engine_mesh *e, fbf_body **b, char *err, size_t size)
{
    const fbf_body_def def = float_def(e);
    return fbf_body_create_from_float(&def, e->vert[0].pos, sizeof(engine_vertex), e->tri[0].v,
                                      sizeof(engine_tri), b, err, size);
}

static void hang(fbf_body *b, const fbf_mesh *m)
{
    const double g[3] = {0.0, 0.0, -1.0};
    fbf_status st;
    ck_assert_int_eq(test_fix_z_at_least(b, m, 0.8), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    st = fbf_body_step(b, 4);
    ck_assert_msg(st == FBF_OK, "step: %s (%s)", fbf_status_string(st), fbf_body_last_error(b));
}

/* The strided float body equals, bit for bit, the body of the double mesh of the same (rounded)
 * values: at rest and after a nonlinear hang. */
START_TEST(float_body_equals_double_body_of_rounded_values)
{
    engine_mesh e = make_engine_mesh();
    fbf_body_def def = test_sphere_def(&e.m, FBF_MODE_NONLINEAR);
    fbf_body *bf = NULL, *bd = NULL;
    char err[FBF_ERROR_SIZE];
    double *pf, *pd;
    const size_t bytes = 3 * (size_t)e.m.vertex_count * sizeof(double);
    fbf_status st = create_float(&e, &bf, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "create_from_float: %s (%s)", fbf_status_string(st), err);
    ck_assert_int_eq(fbf_body_create_ex(&def, &bd, err, sizeof err), FBF_OK);
    ck_assert_int_eq(fbf_body_get_vertex_count(bf), e.m.vertex_count);
    ck_assert_uint_eq(fbf_body_state_hash(bf), fbf_body_state_hash(bd));
    pf = malloc(bytes);
    pd = malloc(bytes);
    ck_assert(pf && pd);
    ck_assert_int_eq(fbf_body_get_rest_positions(bf, pf), FBF_OK);
    ck_assert_int_eq(memcmp(pf, e.m.positions, bytes), 0);
    hang(bf, &e.m);
    hang(bd, &e.m);
    ck_assert_int_eq(fbf_body_get_positions(bf, pf), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(bd, pd), FBF_OK);
    ck_assert_double_gt(test_max_diff(pf, e.m.positions, 3 * e.m.vertex_count), 1e-3); /* moved */
    ck_assert_int_eq(memcmp(pf, pd, bytes), 0);
    ck_assert_uint_eq(fbf_body_state_hash(bf), fbf_body_state_hash(bd));
    free(pf);
    free(pd);
    fbf_body_destroy(bf);
    fbf_body_destroy(bd);
    free_engine_mesh(&e);
}
END_TEST

/* Packed arrays (stride 12) give the body the strided buffers give. */
START_TEST(packed_input_equals_strided_input)
{
    engine_mesh e = make_engine_mesh();
    const fbf_body_def def = float_def(&e);
    const int nv = e.m.vertex_count, nt = e.m.triangle_count;
    float *xyz = malloc(3 * (size_t)nv * sizeof *xyz);
    uint32_t *tri = malloc(3 * (size_t)nt * sizeof *tri);
    fbf_body *packed = NULL, *strided = NULL;
    int i, d;
    ck_assert(xyz && tri);
    for (i = 0; i < nv; i++)
        for (d = 0; d < 3; d++) xyz[3 * i + d] = e.vert[i].pos[d];
    for (i = 0; i < nt; i++)
        for (d = 0; d < 3; d++) tri[3 * i + d] = e.tri[i].v[d];
    ck_assert_int_eq(fbf_body_create_from_float(&def, xyz, 12, tri, 12, &packed, NULL, 0), FBF_OK);
    ck_assert_int_eq(create_float(&e, &strided, NULL, 0), FBF_OK);
    ck_assert_uint_eq(fbf_body_state_hash(packed), fbf_body_state_hash(strided));
    fbf_body_destroy(packed);
    fbf_body_destroy(strided);
    free(xyz);
    free(tri);
    free_engine_mesh(&e);
}
END_TEST

/* expect_refused(e, def, xyz, vstride, tri, tstride, status, words): the call fails with status,
 * leaves *out NULL and writes a message that contains words. */
static void expect_refused(const fbf_body_def *def, const float *xyz, size_t vstride,
                           const uint32_t *tri, size_t tstride, fbf_status want, const char *words)
{
    fbf_body *b = (fbf_body *)(void *)&b; /* not NULL before the call */
    char err[FBF_ERROR_SIZE] = "";
    const fbf_status st = fbf_body_create_from_float(def, xyz, vstride, tri, tstride, &b, err,
                                                     sizeof err);
    ck_assert_msg(st == want, "got %s (%s), want %s", fbf_status_string(st), err,
                  fbf_status_string(want));
    ck_assert_ptr_null(b);
    ck_assert_msg(strstr(err, words) != NULL, "message \"%s\" lacks \"%s\"", err, words);
}

START_TEST(bad_input_is_refused_with_a_status)
{
    engine_mesh e = make_engine_mesh();
    fbf_body_def def = float_def(&e);
    const float *xyz = e.vert[0].pos;
    const uint32_t *tri = e.tri[0].v;
    const size_t vs = sizeof(engine_vertex), ts = sizeof(engine_tri);
    const uint32_t nv = (uint32_t)e.m.vertex_count;
    /* non-finite coordinates */
    e.vert[5].pos[1] = NAN;
    expect_refused(&def, xyz, vs, tri, ts, FBF_E_NOT_FINITE, "vertex 5: coordinate 1");
    e.vert[5].pos[1] = (float)e.m.positions[3 * 5 + 1];
    e.vert[9].pos[2] = INFINITY;
    expect_refused(&def, xyz, vs, tri, ts, FBF_E_NOT_FINITE, "vertex 9: coordinate 2");
    e.vert[9].pos[2] = (float)e.m.positions[3 * 9 + 2];
    /* indices out of range, those that would wrap to a negative int included */
    e.tri[7].v[1] = nv;
    expect_refused(&def, xyz, vs, tri, ts, FBF_E_BAD_MESH, "triangle 7: vertex index");
    e.tri[7].v[1] = 0x80000000u;
    expect_refused(&def, xyz, vs, tri, ts, FBF_E_BAD_MESH, "index 2147483648 ");
    e.tri[7].v[1] = 0xffffffffu;
    expect_refused(&def, xyz, vs, tri, ts, FBF_E_BAD_MESH, "index 4294967295 ");
    e.tri[7].v[1] = (uint32_t)e.m.triangles[3 * 7 + 1];
    /* the usual mesh checks still run: a repeated vertex, an open mesh */
    e.tri[3].v[2] = e.tri[3].v[0];
    expect_refused(&def, xyz, vs, tri, ts, FBF_E_BAD_MESH, "triangle 3: repeats vertex");
    e.tri[3].v[2] = (uint32_t)e.m.triangles[3 * 3 + 2];
    def.triangle_count--;
    expect_refused(&def, xyz, vs, tri, ts, FBF_E_BAD_MESH, "edge");
    def.triangle_count++;
    /* strides: zero, too small, not a multiple of the element */
    expect_refused(&def, xyz, 0, tri, ts, FBF_E_INVALID_ARGUMENT, "vertex stride 0");
    expect_refused(&def, xyz, 8, tri, ts, FBF_E_INVALID_ARGUMENT, "vertex stride 8");
    expect_refused(&def, xyz, 14, tri, ts, FBF_E_INVALID_ARGUMENT, "vertex stride 14");
    expect_refused(&def, xyz, vs, tri, 0, FBF_E_INVALID_ARGUMENT, "triangle stride 0");
    expect_refused(&def, xyz, vs, tri, 6, FBF_E_INVALID_ARGUMENT, "triangle stride 6");
    /* a stride times the count past the address space (read nothing: refused before) */
    expect_refused(&def, xyz, (size_t)-1 / 4 * 4, tri, ts, FBF_E_INVALID_ARGUMENT,
                   "do not fit in memory");
    expect_refused(&def, xyz, vs, tri, (size_t)-1 / 8 * 4, FBF_E_INVALID_ARGUMENT,
                   "do not fit in memory");
    /* NULL and misaligned arrays, a def that also has double arrays, counts */
    expect_refused(&def, NULL, vs, tri, ts, FBF_E_INVALID_ARGUMENT, "xyz is NULL");
    expect_refused(&def, xyz, vs, NULL, ts, FBF_E_INVALID_ARGUMENT, "triangles is NULL");
    expect_refused(&def, (const float *)(const void *)((const char *)xyz + 1), vs, tri, ts,
                   FBF_E_INVALID_ARGUMENT, "xyz is not aligned");
    def.positions = e.m.positions;
    expect_refused(&def, xyz, vs, tri, ts, FBF_E_INVALID_ARGUMENT, "must be NULL");
    def.positions = NULL;
    def.vertex_count = 3;
    expect_refused(&def, xyz, vs, tri, ts, FBF_E_INVALID_ARGUMENT, "vertex_count >= 4");
    def.vertex_count = (int)nv;
    expect_refused(NULL, xyz, vs, tri, ts, FBF_E_INVALID_ARGUMENT, "def is NULL");
    ck_assert_int_eq(fbf_body_create_from_float(&def, xyz, vs, tri, ts, NULL, NULL, 0),
                     FBF_E_INVALID_ARGUMENT);
    free_engine_mesh(&e);
}
END_TEST

/* Every allocation create makes goes through the def's allocator: each one failing in turn gives
 * FBF_E_NOMEM and leaks nothing; with none failing the body is made and freed. */
typedef struct alloc_ctx {
    engine_mesh *e;
} alloc_ctx;

static fbf_status create_with(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    alloc_ctx *c = ctx;
    fbf_body_def def = float_def(c->e);
    fbf_body *b = NULL;
    fbf_status st;
    (void)state;
    def.allocator = a;
    st = fbf_body_create_from_float(&def, c->e->vert[0].pos, sizeof(engine_vertex),
                                    c->e->tri[0].v, sizeof(engine_tri), &b, NULL, 0);
    fbf_body_destroy(b);
    return st;
}

START_TEST(failed_allocations_leak_nothing)
{
    engine_mesh e = make_engine_mesh();
    alloc_ctx c;
    long calls;
    c.e = &e;
    calls = for_each_failing_allocation(create_with, &c, 100000);
    ck_assert_int_gt(calls, 2); /* the two arrays read from the input, the body's own */
    free_engine_mesh(&e);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Normals.
 */

/* The largest |n_i - exact_i| over the vertices of an icosphere(sub) of radius 1 scaled by
 * (sx, sy, sz), where exact is the ellipsoid's normal (x/sx^2, y/sy^2, z/sz^2), unit. */
static double normal_error(int sub, double sx, double sy, double sz)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b = NULL;
    double *n, worst = 0.0;
    const double s[3] = {sx, sy, sz};
    int i, d;
    ck_assert_int_eq(fbf_mesh_icosphere(sub, 1.0, NULL, &m), FBF_OK);
    for (i = 0; i < m.vertex_count; i++)
        for (d = 0; d < 3; d++) m.positions[3 * i + d] *= s[d];
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    n = malloc(3 * (size_t)m.vertex_count * sizeof *n);
    ck_assert_ptr_nonnull(n);
    ck_assert_int_eq(fbf_body_get_normals(b, n), FBF_OK);
    for (i = 0; i < m.vertex_count; i++) {
        const double *p = m.positions + 3 * i;
        double g[3], len = 0.0, err = 0.0;
        for (d = 0; d < 3; d++) {
            g[d] = p[d] / (s[d] * s[d]);
            len += g[d] * g[d];
        }
        for (d = 0; d < 3; d++) err += pow(n[3 * i + d] - g[d] / sqrt(len), 2);
        if (sqrt(err) > worst) worst = sqrt(err);
    }
    free(n);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return worst;
}

/* A sphere's normals are radial, an ellipsoid's along its gradient. Area-weighted normals are
 * exact where a vertex's ring is symmetric (every vertex of icosphere(1)) and first order in h
 * elsewhere (Meek and Walton 2000; measured here: the largest error 0.0236, 0.0118, 0.0059 on the
 * sphere at subdivisions 2, 3, 4, the ellipsoid's 0.039, 0.021, 0.011): each subdivision halves
 * h and the error. A wrong sign, weight or scale leaves an O(1) error that does not fall. */
START_TEST(sphere_and_ellipsoid_normals_converge)
{
    const double s1 = normal_error(1, 1, 1, 1), e1 = normal_error(1, 1, 2, 3);
    const double s2 = normal_error(2, 1, 1, 1), s3 = normal_error(3, 1, 1, 1),
                 s4 = normal_error(4, 1, 1, 1);
    const double e2 = normal_error(2, 1, 2, 3), e3 = normal_error(3, 1, 2, 3),
                 e4 = normal_error(4, 1, 2, 3);
    ck_assert_msg(s1 < 1e-14 && e1 < 1e-14, "icosphere(1): %g %g", s1, e1);
    ck_assert_msg(s2 < 0.03 && s3 < s2 / 1.8 && s4 < s3 / 1.8, "sphere: %g %g %g", s2, s3, s4);
    ck_assert_msg(e2 < 0.05 && e3 < e2 / 1.7 && e4 < e3 / 1.8, "ellipsoid: %g %g %g", e2, e3, e4);
}
END_TEST

/* After a hang (a shape the rest mesh does not have): unit, outward, equal to the direction of
 * the paper's vertex area vectors S_i (Eq. 1-2, computed by the step's own geometry), and the
 * float version is the double one rounded. */
START_TEST(normals_of_a_deformed_body)
{
    engine_mesh e = make_engine_mesh();
    fbf_body *b = NULL;
    const int nv = e.m.vertex_count;
    double *n = malloc(3 * (size_t)nv * sizeof *n), *s = malloc(3 * (size_t)nv * sizeof *s);
    double *rest = malloc(3 * (size_t)nv * sizeof *rest), *p, c[3] = {0, 0, 0}, moved = 0.0;
    float *nf = malloc(3 * (size_t)nv * sizeof *nf);
    int i, d;
    ck_assert(n && s && rest && nf);
    ck_assert_int_eq(create_float(&e, &b, NULL, 0), FBF_OK);
    ck_assert_int_eq(fbf_body_get_normals(b, rest), FBF_OK);
    hang(b, &e.m);
    ck_assert_int_eq(fbf_body_get_normals(b, n), FBF_OK);
    ck_assert_int_eq(fbf_body_get_vertex_areas(b, s), FBF_OK);
    ck_assert_int_eq(fbf_body_get_normals_f(b, nf), FBF_OK);
    p = test_positions(b);
    for (i = 0; i < nv; i++)
        for (d = 0; d < 3; d++) c[d] += p[3 * i + d] / nv;
    for (i = 0; i < nv; i++) {
        const double *ni = n + 3 * i, *si = s + 3 * i;
        const double sl = sqrt(si[0] * si[0] + si[1] * si[1] + si[2] * si[2]);
        double out = 0.0;
        ck_assert_double_eq_tol(ni[0] * ni[0] + ni[1] * ni[1] + ni[2] * ni[2], 1.0, 1e-14);
        for (d = 0; d < 3; d++) {
            ck_assert_double_eq_tol(ni[d], si[d] / sl, 1e-12);
            ck_assert(nf[3 * i + d] == (float)ni[d]);
            out += ni[d] * (p[3 * i + d] - c[d]);
            moved = fmax(moved, fabs(ni[d] - rest[3 * i + d]));
        }
        ck_assert_msg(out > 0.0, "vertex %d: normal points inward", i);
    }
    ck_assert_double_gt(moved, 1e-3); /* the shape, and so the normals, changed */
    ck_assert_int_eq(fbf_body_get_normals(NULL, n), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_normals(b, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_normals_f(NULL, nf), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_normals_f(b, NULL), FBF_E_INVALID_ARGUMENT);
    free(p);
    free(n);
    free(s);
    free(rest);
    free(nf);
    fbf_body_destroy(b);
    free_engine_mesh(&e);
}
END_TEST

Suite *float_input_suite(void)
{
    Suite *s = suite_create("float_input");
    TCase *input = tcase_create("input");
    TCase *normals = tcase_create("normals");
    tcase_set_timeout(input, 120);
    tcase_set_timeout(normals, 120);
    tcase_add_test(input, float_body_equals_double_body_of_rounded_values);
    tcase_add_test(input, packed_input_equals_strided_input);
    tcase_add_test(input, bad_input_is_refused_with_a_status);
    tcase_add_test(input, failed_allocations_leak_nothing);
    tcase_add_test(normals, sphere_and_ellipsoid_normals_converge);
    tcase_add_test(normals, normals_of_a_deformed_body);
    suite_add_tcase(s, input);
    suite_add_tcase(s, normals);
    return s;
}
