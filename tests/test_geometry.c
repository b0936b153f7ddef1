/* The paper's geometry routines: Table 1, neighborhoods, Eq. 1-2, and their argument checks. */
#include "fiberfluid/paper.h"
#include "cases.h"
#include "helpers.h"
#include "assembly.h"
#include "geometry.h"
#include "suites.h"

#include <math.h>
#include <string.h>

static void paper_from(fbf_paper *p, const fbf_mesh *m)
{
    ck_assert_int_eq(fbf_paper_init_mesh(p, m->vertex_count, m->positions, m->triangle_count,
                                         m->triangles, NULL), FBF_OK);
    ck_assert_int_eq(fbf_vector_A(p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(p), FBF_OK);
}

/* Table 1 of the paper: surface areas for circumradius 1, and sum |S_i| = sum |A_k| (Eq. 2). */
static void check_table1(fbf_status (*make)(fbf_mesh *), double expected, double tol)
{
    fbf_mesh m;
    fbf_paper p;
    ck_assert_int_eq(make(&m), FBF_OK);
    paper_from(&p, &m);
    ck_assert_double_eq_tol(p.AreaFacesTotal, expected, tol);
    ck_assert_double_eq_tol(p.AreaVertexTotal, p.AreaFacesTotal, 1e-12 * p.AreaFacesTotal);
    fbf_paper_free(&p);
    fbf_mesh_free(&m);
}

static fbf_status make_octahedron(fbf_mesh *m) { return fbf_mesh_octahedron(1.0, NULL, m); }
static fbf_status make_icosahedron(fbf_mesh *m) { return fbf_mesh_icosahedron(1.0, NULL, m); }
static fbf_status make_icosphere3(fbf_mesh *m) { return fbf_mesh_icosphere(3, 1.0, NULL, m); }

START_TEST(table1_octahedron) { check_table1(make_octahedron, 6.92820, 5e-6); }
END_TEST

START_TEST(table1_icosahedron) { check_table1(make_icosahedron, 9.57454, 5e-6); }
END_TEST

START_TEST(table1_icosphere_642)
{
    fbf_mesh m;
    ck_assert_int_eq(fbf_mesh_icosphere(3, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 642);
    ck_assert_int_eq(m.triangle_count, 1280);
    fbf_mesh_free(&m);
    check_table1(make_icosphere3, 12.5065, 5e-5);
}
END_TEST

/* Tetrahedron with faces 1:(1,3,2) 2:(1,2,4) 3:(2,3,4) 4:(1,4,3), outward. */
static void tetrahedron(fbf_paper *p)
{
    static const double xyz[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    static const int tri[] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
    ck_assert_int_eq(fbf_paper_init_mesh(p, 4, xyz, 4, tri, NULL), FBF_OK);
}

START_TEST(neighborhoods_tetrahedron)
{
    /* Hand count: vertex 1 is on faces 1, 2, 4; vertex 2 on 1, 2, 3; 3 on 1, 3, 4; 4 on 2, 3, 4. */
    static const int expected[5][4] = {{0}, {0, 1, 2, 4}, {0, 1, 2, 3}, {0, 1, 3, 4},
                                       {0, 2, 3, 4}};
    fbf_paper p;
    int i, kk;
    tetrahedron(&p);
    ck_assert_int_eq(fbf_neighborhoods(&p), FBF_OK);
    for (i = 1; i <= 4; i++) {
        ck_assert_int_eq(p.NFacesSharingVertex[i], 3);
        for (kk = 1; kk <= 3; kk++) ck_assert_int_eq(p.Shared[i][kk], expected[i][kk]);
    }
    fbf_paper_free(&p);
}
END_TEST

START_TEST(neighborhoods_octahedron)
{
    fbf_mesh m;
    fbf_paper p;
    int i, kk, c, total = 0;
    ck_assert_int_eq(fbf_mesh_octahedron(1.0, NULL, &m), FBF_OK);
    paper_from(&p, &m);
    for (i = 1; i <= 6; i++) {
        ck_assert_int_eq(p.NFacesSharingVertex[i], 4);
        for (kk = 1; kk <= 4; kk++) {
            int k = p.Shared[i][kk], found = 0;
            for (c = 1; c <= 3; c++) found += p.V[c][k] == i;
            ck_assert_int_eq(found, 1); /* the listed face really touches i */
            total++;
        }
    }
    ck_assert_int_eq(total, 3 * 8);
    /* By symmetry every S_i points radially out with the same length. */
    for (i = 1; i <= 6; i++) {
        double dot = p.PerpendicularVertexX[i] * p.X[i] + p.PerpendicularVertexY[i] * p.Y[i] +
                     p.PerpendicularVertexZ[i] * p.Z[i];
        ck_assert_double_eq_tol(dot, p.PerpendicularVertex[i], 1e-12);
        ck_assert_double_eq_tol(p.PerpendicularVertex[i], 6.92820323027551 / 6, 1e-12);
    }
    fbf_paper_free(&p);
    fbf_mesh_free(&m);
}
END_TEST

/* The paper's rectangle: corners (+-15, +-20), S_i = 7 (+-4, +-3), |S_i| = 35. */
START_TEST(vector_S_rectangle)
{
    fbf_paper p;
    int i;
    paper_rectangle(&p);
    ck_assert_int_eq(fbf_vector_A(&p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(&p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(&p), FBF_OK);
    ck_assert_double_eq_tol(p.AreaFacesTotal, 140.0, 1e-12);
    for (i = 1; i <= 4; i++) {
        ck_assert_double_eq_tol(p.PerpendicularVertexX[i], 28.0 * (p.X[i] > 0 ? 1 : -1), 1e-12);
        ck_assert_double_eq_tol(p.PerpendicularVertexY[i], 21.0 * (p.Y[i] > 0 ? 1 : -1), 1e-12);
        ck_assert_double_eq_tol(p.PerpendicularVertex[i], 35.0, 1e-12);
    }
    fbf_paper_free(&p);
}
END_TEST

START_TEST(geometry_rejects_bad_input)
{
    fbf_paper p;
    tetrahedron(&p);
    p.V[2][3] = 5; /* vertex number out of 1..4 */
    ck_assert_int_eq(fbf_vector_A(&p), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_neighborhoods(&p), FBF_E_INVALID_ARGUMENT);
    p.V[2][3] = 0;
    ck_assert_int_eq(fbf_vector_A(&p), FBF_E_INVALID_ARGUMENT);
    p.V[2][3] = 3; /* face 3 becomes (2, 3, 4) again */
    p.Y[2] = NAN;
    ck_assert_int_eq(fbf_vector_A(&p), FBF_E_NOT_FINITE);
    p.Y[2] = 0.0;
    p.V[3][3] = 3; /* face (2, 3, 3): zero area */
    ck_assert_int_eq(fbf_vector_A(&p), FBF_E_BAD_MESH);
    p.V[3][3] = 4;
    ck_assert_int_eq(fbf_vector_A(&p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(&p), FBF_E_INVALID_ARGUMENT); /* neighborhoods not run yet */
    fbf_paper_free(&p);

    ck_assert_int_eq(fbf_paper_init(&p, 4, 10, 10, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_paper_init(&p, 3, 3, 10, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_paper_init(NULL, 3, 10, 10, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_vector_A(NULL), FBF_E_INVALID_ARGUMENT);
}
END_TEST

/* The body's per-step fbf__face_areas (no index or position pre-checks): the same areas as
 * fbf_vector_A, and the same statuses for areas that overflow, a NaN or infinite position and a
 * collapsed face. */
START_TEST(face_areas_match_vector_A)
{
    fbf_paper p;
    double saved[4][5], total; /* |A_k|, A_k at indices 0..4 (0 unused) */
    int k;
    tetrahedron(&p);
    ck_assert_int_eq(fbf_vector_A(&p), FBF_OK);
    memcpy(saved[0], p.PerpendicularFace, sizeof saved[0]);
    memcpy(saved[1], p.PerpendicularFaceX, sizeof saved[1]);
    memcpy(saved[2], p.PerpendicularFaceY, sizeof saved[2]);
    memcpy(saved[3], p.PerpendicularFaceZ, sizeof saved[3]);
    total = p.AreaFacesTotal;
    memset(p.PerpendicularFace, 0, sizeof saved[0]);
    memset(p.PerpendicularFaceX, 0, sizeof saved[1]);
    memset(p.PerpendicularFaceY, 0, sizeof saved[2]);
    memset(p.PerpendicularFaceZ, 0, sizeof saved[3]);
    ck_assert_int_eq(fbf__face_areas(&p), FBF_OK);
    ck_assert(memcmp(saved[0], p.PerpendicularFace, sizeof saved[0]) == 0);
    ck_assert(memcmp(saved[1], p.PerpendicularFaceX, sizeof saved[1]) == 0);
    ck_assert(memcmp(saved[2], p.PerpendicularFaceY, sizeof saved[2]) == 0);
    ck_assert(memcmp(saved[3], p.PerpendicularFaceZ, sizeof saved[3]) == 0);
    ck_assert(p.AreaFacesTotal == total);
    for (k = 1; k <= 4; k++) { /* finite positions whose areas overflow to +Inf: degenerate */
        p.X[k] *= 1e200;
        p.Y[k] *= 1e200;
        p.Z[k] *= 1e200;
    }
    ck_assert_int_eq(fbf_vector_A(&p), FBF_E_BAD_MESH);
    ck_assert_int_eq(fbf__face_areas(&p), FBF_E_BAD_MESH);
    for (k = 1; k <= 4; k++) {
        p.X[k] /= 1e200;
        p.Y[k] /= 1e200;
        p.Z[k] /= 1e200;
    }
    p.Z[3] = INFINITY;
    ck_assert_int_eq(fbf__face_areas(&p), FBF_E_NOT_FINITE);
    p.Z[3] = NAN;
    ck_assert_int_eq(fbf__face_areas(&p), FBF_E_NOT_FINITE);
    p.Z[3] = p.Z[2];
    p.X[3] = p.X[2];
    p.Y[3] = p.Y[2]; /* vertex 3 onto vertex 2: the faces through both collapse */
    ck_assert_int_eq(fbf__face_areas(&p), FBF_E_BAD_MESH);
    fbf_paper_free(&p);
}
END_TEST

/* fbf__add_pressure_load with an old acceleration: the new load less the old one (Eq. 4), in
 * one pass, and exactly nothing when the acceleration does not change. */
START_TEST(pressure_load_change)
{
    const double a[3] = {0.3, -0.2, -9.0}, b[3] = {-0.1, 0.4, -4.0};
    double B1[14] = {0}, B2[14] = {0}, B3[14] = {0}, B4[14] = {0}, err = 0.0;
    fbf_paper p;
    int r;
    tetrahedron(&p);
    ck_assert_int_eq(fbf_neighborhoods(&p), FBF_OK);
    ck_assert_int_eq(fbf_vector_A(&p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(&p), FBF_OK);
    fbf__add_pressure_load(&p, a, NULL, 2.0, B1);
    fbf__add_pressure_load(&p, b, NULL, 2.0, B2);
    fbf__add_pressure_load(&p, a, b, 2.0, B3);
    fbf__add_pressure_load(&p, a, a, 2.0, B4);
    for (r = 1; r <= 12; r++) {
        err = fmax(err, fabs(B3[r] - (B1[r] - B2[r])));
        ck_assert(B4[r] == 0.0);
    }
    ck_assert_double_le(err, 1e-14);
    ck_assert(B1[1] != B2[1] || B1[3] != B2[3]); /* the two loads differ */
    ck_assert(B3[0] == 0.0 && B3[13] == 0.0);    /* nothing outside B[1..3N] */
    fbf_paper_free(&p);
}
END_TEST

/* A guard on the build flags: GCC 12.2 at -O2 (with loop distribution into memcpy/memset)
 * compiled this loop, over arrays it cannot see the origin of, into "zero Z, then copy Z", and
 * the copy got zeros. The Makefile's -fno-tree-loop-distribute-patterns keeps the order. */
START_TEST(copy_before_overwrite)
{
    fbf_paper p;
    double copy[3][5];
    int k, wrong = 0;
    tetrahedron(&p);
    ck_assert_int_eq(fbf_vector_A(&p), FBF_OK);
    for (k = 1; k <= 4; k++) {
        copy[0][k] = p.PerpendicularFaceX[k];
        copy[1][k] = p.PerpendicularFaceY[k];
        copy[2][k] = p.PerpendicularFaceZ[k];
        p.PerpendicularFaceX[k] = 0.0;
        p.PerpendicularFaceZ[k] = 0.0;
    }
    ck_assert_int_eq(fbf_vector_A(&p), FBF_OK);
    for (k = 1; k <= 4; k++)
        wrong += copy[0][k] != p.PerpendicularFaceX[k] || copy[1][k] != p.PerpendicularFaceY[k] ||
                 copy[2][k] != p.PerpendicularFaceZ[k];
    ck_assert_int_eq(wrong, 0);
    fbf_paper_free(&p);
}
END_TEST

START_TEST(vertex_on_no_face_is_bad_mesh)
{
    static const double xyz[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 5, 5, 5};
    static const int tri[] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
    fbf_paper p;
    ck_assert_int_eq(fbf_paper_init_mesh(&p, 5, xyz, 4, tri, NULL), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(&p), FBF_E_BAD_MESH);
    fbf_paper_free(&p);
}
END_TEST

/* fbf_paper_init(3 vertices, 10 triangles, 16 fibers), freed when it succeeds. */
static fbf_status paper_init_case(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    fbf_paper p;
    const fbf_status st = fbf_paper_init(&p, 3, 10, 16, a);
    (void)state;
    (void)ctx;
    if (st == FBF_OK) fbf_paper_free(&p);
    return st;
}

START_TEST(paper_init_out_of_memory)
{
    ck_assert_int_gt(for_each_failing_allocation(paper_init_case, NULL, 100), 0);
}
END_TEST

Suite *geometry_suite(void)
{
    Suite *s = suite_create("geometry");
    TCase *t = tcase_create("geometry");
    tcase_add_test(t, table1_octahedron);
    tcase_add_test(t, table1_icosahedron);
    tcase_add_test(t, table1_icosphere_642);
    tcase_add_test(t, neighborhoods_tetrahedron);
    tcase_add_test(t, neighborhoods_octahedron);
    tcase_add_test(t, vector_S_rectangle);
    tcase_add_test(t, geometry_rejects_bad_input);
    tcase_add_test(t, face_areas_match_vector_A);
    tcase_add_test(t, pressure_load_change);
    tcase_add_test(t, copy_before_overwrite);
    tcase_add_test(t, vertex_on_no_face_is_bad_mesh);
    tcase_add_test(t, paper_init_out_of_memory);
    suite_add_tcase(s, t);
    return s;
}
