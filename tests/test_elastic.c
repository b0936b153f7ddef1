/* Issue 21, the elastic model (FBF_MODEL_ELASTIC, src/elastic.c): solutions the continuum
 * satisfies exactly (the Kelvin field of a point force outside the body, a uniform deviatoric
 * strain, rigid motions) with their errors falling under refinement, objectivity (and the
 * fibers' lag, as what it is), the refusals, clones sharing the stiffness. The FEM comparisons
 * are the validation suite's (tests/test_fem.c, docs/validation.md). */
#include "helpers.h"
#include "suites.h"

#include "elastic.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* ---------------------------------------------------------------------------------------------
 * Bodies and the exact fields.
 */

typedef struct sphere {
    fbf_mesh m;
    fbf_body *b;
    double E;
} sphere;

static fbf_body *elastic_body(const fbf_mesh *m, double E, fbf_body_def *out_def)
{
    fbf_body_def def = test_def_for_mesh(m);
    fbf_body *b = NULL;
    char err[256] = "";
    fbf_status st;
    def.model = FBF_MODEL_ELASTIC;
    def.elastic_modulus = E;
    def.density = 0.0;
    st = fbf_body_create_ex(&def, &b, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "elastic body: %s (%s)", fbf_status_string(st), err);
    if (out_def) *out_def = def;
    return b;
}

static void sphere_make_with(sphere *s, int subdivisions, double E, fbf_volume volume)
{
    fbf_body_def def;
    fbf_body *b = NULL;
    ck_assert_int_eq(fbf_mesh_icosphere(subdivisions, 1.0, NULL, &s->m), FBF_OK);
    s->E = E;
    s->b = elastic_body(&s->m, E, &def);
    if (volume == def.volume) return;
    def.volume = volume;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    fbf_body_destroy(s->b);
    s->b = b;
}

static void sphere_make(sphere *s, int subdivisions, double E)
{
    sphere_make_with(s, subdivisions, E, FBF_VOLUME_EXACT);
}

static void sphere_free(sphere *s)
{
    fbf_body_destroy(s->b);
    fbf_mesh_free(&s->m);
}

/* An exact solution at x: displacement u and stress sigma. */
typedef void (*field_fn)(const double x[3], double mu, double u[3], double sigma[3][3]);

/* Kelvin's point force P at x0 outside the unit sphere (../shared/design/elastic.md): at
 * nu = 0.5, u = (P + d (d.P) / |d|^2) / (8 pi mu |d|), sigma = -3 d d (d.P) / (4 pi |d|^5). */
static void kelvin_field(const double x[3], double mu, double u[3], double sigma[3][3])
{
    static const double x0[3] = {1.4, 0.3, 0.5}, P[3] = {0.3, -0.2, 1.0};
    const double d[3] = {x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]};
    const double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double dP = d[0] * P[0] + d[1] * P[1] + d[2] * P[2];
    int i, k;
    for (i = 0; i < 3; i++) {
        u[i] = (P[i] + d[i] * dP / (r * r)) / (8.0 * PI * mu * r);
        for (k = 0; k < 3; k++) sigma[i][k] = -3.0 * d[i] * d[k] * dP / (4.0 * PI * pow(r, 5));
    }
}

/* u = eps x with eps symmetric and traceless (incompressible), sigma = 2 mu eps. */
static void deviatoric_field(const double x[3], double mu, double u[3], double sigma[3][3])
{
    static const double eps[3][3] = {{0.03, 0.01, 0.0}, {0.01, -0.01, 0.005}, {0.0, 0.005, -0.02}};
    int i, k;
    for (i = 0; i < 3; i++) {
        u[i] = 0.0;
        for (k = 0; k < 3; k++) {
            u[i] += eps[i][k] * x[k];
            sigma[i][k] = 2.0 * mu * eps[i][k];
        }
    }
}

/* Nodal forces F = M t of the traction t = sigma n at the vertices (n the sphere's normal), M
 * the consistent surface mass matrix: the loads the model's K u = F pairs with. */
static void nodal_forces(const fbf_mesh *m, field_fn field, double mu, double *F)
{
    const int N = m->vertex_count;
    double *t = calloc(3 * (size_t)N, sizeof *t);
    int i, e, a, c, d, k;
    ck_assert_ptr_nonnull(t);
    for (i = 0; i < N; i++) {
        const double *x = m->positions + 3 * i;
        const double len = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        double u[3], s[3][3];
        field(x, mu, u, s);
        for (d = 0; d < 3; d++)
            for (k = 0; k < 3; k++) t[3 * i + d] += s[d][k] * x[k] / len;
    }
    memset(F, 0, 3 * (size_t)N * sizeof *F);
    for (e = 0; e < m->triangle_count; e++) {
        const int *v = m->triangles + 3 * e;
        double p[3], q[3], cr[3], area;
        for (k = 0; k < 3; k++) {
            p[k] = m->positions[3 * v[1] + k] - m->positions[3 * v[0] + k];
            q[k] = m->positions[3 * v[2] + k] - m->positions[3 * v[0] + k];
        }
        cr[0] = p[1] * q[2] - p[2] * q[1];
        cr[1] = p[2] * q[0] - p[0] * q[2];
        cr[2] = p[0] * q[1] - p[1] * q[0];
        area = 0.5 * sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
        for (a = 0; a < 3; a++)
            for (c = 0; c < 3; c++)
                for (d = 0; d < 3; d++)
                    F[3 * v[a] + d] += area * (a == c ? 1.0 / 6.0 : 1.0 / 12.0) * t[3 * v[c] + d];
    }
    free(t);
}

/* The field's displacement prescribed on the cap z < -0.8 (fixed there), its tractions applied
 * everywhere else; returns max |u - u_exact| / max |u_exact| over the vertices. Under linear
 * elasticity's incompressibility, the linearised volume row (FBF_VOLUME_PAPER): the exact
 * volume would add its second-order correction, a floor of the order of the strain (2 % for
 * the deviatoric field at every mesh). */
static double mixed_problem_error(int subdivisions, field_fn field)
{
    sphere s;
    double *F, *u, *exact, err = 0.0, size = 0.0;
    const double mu = 1.0 / 3.0;
    int i, k, N;
    sphere_make_with(&s, subdivisions, 1.0, FBF_VOLUME_PAPER);
    N = s.m.vertex_count;
    F = calloc(3 * (size_t)N, sizeof *F);
    u = calloc(3 * (size_t)N, sizeof *u);
    exact = calloc(3 * (size_t)N, sizeof *exact);
    ck_assert(F && u && exact);
    nodal_forces(&s.m, field, mu, F);
    for (i = 0; i < N; i++) {
        double sig[3][3];
        field(s.m.positions + 3 * i, mu, exact + 3 * i, sig);
        if (s.m.positions[3 * i + 2] < -0.8) {
            ck_assert_int_eq(fbf_body_fix(s.b, i, FBF_AXIS_ALL), FBF_OK);
            ck_assert_int_eq(fbf_body_set_displacement(s.b, i, exact + 3 * i), FBF_OK);
        } else {
            ck_assert_int_eq(fbf_body_set_force(s.b, i, F + 3 * i), FBF_OK);
        }
    }
    ck_assert_int_eq(fbf_body_step(s.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(s.b, u), FBF_OK);
    for (i = 0; i < N; i++)
        for (k = 0; k < 3; k++) {
            err = fmax(err, fabs(u[3 * i + k] - exact[3 * i + k]));
            size = fmax(size, fabs(exact[3 * i + k]));
        }
    free(F);
    free(u);
    free(exact);
    sphere_free(&s);
    return err / size;
}

/* ---------------------------------------------------------------------------------------------
 * Manufactured solutions.
 */

/* The Kelvin field: the error falls at an order of at least 1 in the mesh size (h halves from
 * 162 to 642 vertices; measured 3.5e-2 -> 1.6e-2, docs/validation.md) and is under 2 % at
 * 642. */
START_TEST(kelvin_field_converges)
{
    const double coarse = mixed_problem_error(2, kelvin_field);
    double fine;
    ck_assert_msg(coarse < 0.05, "Kelvin field at 162 vertices: %.3e", coarse);
    if (TEST_LIGHT) { /* the 642 body is slow there: the order is the default build's */
        test_skip("elastic: the Kelvin field's order (642 vertices) under sanitizers, coverage");
        return;
    }
    fine = mixed_problem_error(3, kelvin_field);
    ck_assert_msg(fine < 0.02, "Kelvin field at 642 vertices: %.3e", fine);
    ck_assert_msg(log2(coarse / fine) >= 1.0, "order %.2f (%.3e -> %.3e)", log2(coarse / fine),
                  coarse, fine);
}
END_TEST

/* A uniform deviatoric strain: within 1.5 % at 642 vertices (measured 2.2e-2 -> 8.2e-3 from
 * 162; 2562 is docs/validation.md's). */
START_TEST(uniform_deviatoric_strain)
{
    const double coarse = mixed_problem_error(2, deviatoric_field);
    ck_assert_msg(coarse < 0.04, "deviatoric strain at 162 vertices: %.3e", coarse);
    if (TEST_LIGHT) {
        test_skip("elastic: the deviatoric strain at 642 vertices under sanitizers, coverage");
        return;
    }
    {
        const double fine = mixed_problem_error(3, deviatoric_field);
        ck_assert_msg(fine < 0.015 && log2(coarse / fine) >= 1.0,
                      "deviatoric strain at 642 vertices: %.3e (162: %.3e)", fine, coarse);
    }
}
END_TEST

/* Rigid motion u = c + w x x prescribed on three vertices not on a line: every vertex follows
 * to rounding and the supports carry nothing (the continuum's K has the six rigid motions as
 * null vectors; src/elastic.h projects them out exactly). Under the linearised volume row
 * (FBF_VOLUME_PAPER: linear elasticity's incompressibility, int u.n = 0, which w x x keeps
 * exactly); the exact volume is the next test's. */
static void rigid_motion(const double x[3], double u[3])
{
    static const double c[3] = {0.01, -0.02, 0.005}, w[3] = {0.002, -0.001, 0.003};
    u[0] = c[0] + w[1] * x[2] - w[2] * x[1];
    u[1] = c[1] + w[2] * x[0] - w[0] * x[2];
    u[2] = c[2] + w[0] * x[1] - w[1] * x[0];
}

START_TEST(rigid_motion_followed_to_rounding)
{
    sphere s;
    const int held[3] = {0, 5, 9};
    double *u, *r, worst = 0.0, reaction = 0.0;
    int i, k, N;
    sphere_make_with(&s, 2, 1.0, FBF_VOLUME_PAPER);
    N = s.m.vertex_count;
    u = calloc(3 * (size_t)N, sizeof *u);
    r = calloc(3 * (size_t)N, sizeof *r);
    ck_assert(u && r);
    for (k = 0; k < 3; k++) {
        double d[3];
        rigid_motion(s.m.positions + 3 * held[k], d);
        ck_assert_int_eq(fbf_body_fix(s.b, held[k], FBF_AXIS_ALL), FBF_OK);
        ck_assert_int_eq(fbf_body_set_displacement(s.b, held[k], d), FBF_OK);
    }
    ck_assert_int_eq(fbf_body_step(s.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(s.b, u), FBF_OK);
    ck_assert_int_eq(fbf_body_get_reactions(s.b, r), FBF_OK);
    for (i = 0; i < N; i++) {
        double d[3];
        rigid_motion(s.m.positions + 3 * i, d);
        for (k = 0; k < 3; k++) {
            worst = fmax(worst, fabs(u[3 * i + k] - d[k]));
            reaction = fmax(reaction, fabs(r[3 * i + k]));
        }
    }
    ck_assert_msg(worst < 1e-12, "rigid motion followed to %.3e", worst);
    /* the load scale: E R times the motion (0.02) */
    ck_assert_msg(reaction < 1e-9 * 0.02, "reactions %.3e", reaction);
    free(u);
    free(r);
    sphere_free(&s);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Objectivity: the support turned by a small rotation.
 */

/* The cap z > 0.8 of a sphere turned about the x axis by the linearised rotation w x x; returns
 * the largest deviation of any vertex from that rigid motion over its largest displacement, and
 * the largest reaction over E R |w| R (the load scale). */
static void turn_support(fbf_model model, fbf_volume volume, double *deviation, double *reaction)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b = NULL;
    const double w = 1e-3;
    double *u, *r, worst = 0.0, move = 0.0, force = 0.0;
    int i, k, N;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    N = m.vertex_count;
    def = test_def_for_mesh(&m);
    def.model = model;
    def.volume = volume;
    def.density = 0.0;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    u = calloc(3 * (size_t)N, sizeof *u);
    r = calloc(3 * (size_t)N, sizeof *r);
    ck_assert(u && r);
    for (i = 0; i < N; i++) {
        const double *x = m.positions + 3 * i, d[3] = {0.0, -w * x[2], w * x[1]};
        if (x[2] <= 0.8) continue;
        ck_assert_int_eq(fbf_body_fix(b, i, FBF_AXIS_ALL), FBF_OK);
        ck_assert_int_eq(fbf_body_set_displacement(b, i, d), FBF_OK);
    }
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
    ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
    for (i = 0; i < N; i++) {
        const double *x = m.positions + 3 * i, d[3] = {0.0, -w * x[2], w * x[1]};
        for (k = 0; k < 3; k++) {
            worst = fmax(worst, fabs(u[3 * i + k] - d[k]));
            move = fmax(move, fabs(d[k]));
            force = fmax(force, fabs(r[3 * i + k]));
        }
    }
    *deviation = worst / move;
    *reaction = force / (1.0 * w); /* E = 1 (elastic_modulus and young's defaults), R = 1 */
    free(u);
    free(r);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}

/* Under linear elasticity's own incompressibility (the linearised volume row, FBF_VOLUME_PAPER)
 * the solid follows to rounding with no reaction. The exact volume (the default) is a nonlinear
 * constraint that a linearised rotation breaks at second order (it grows the volume by w^2/2 of
 * the moment of the body about the axis): the pressure that keeps the volume then pushes, and
 * the body follows within 1e-3 (measured 4e-4 at w = 1e-3) with reactions of order w^2
 * (docs/method.md, "The elastic model"). */
START_TEST(rotation_of_the_support_moves_the_solid_rigidly)
{
    double deviation, reaction;
    turn_support(FBF_MODEL_ELASTIC, FBF_VOLUME_PAPER, &deviation, &reaction);
    ck_assert_msg(deviation <= 1e-9, "elastic: deviation %.3e of the rotation", deviation);
    ck_assert_msg(reaction <= 1e-9, "elastic: reactions %.3e of the load scale", reaction);
    turn_support(FBF_MODEL_ELASTIC, FBF_VOLUME_EXACT, &deviation, &reaction);
    ck_assert_msg(deviation <= 1e-3, "elastic, exact volume: deviation %.3e", deviation);
    ck_assert_msg(reaction <= 1e-3, "elastic, exact volume: reactions %.3e", reaction);
}
END_TEST

/* The fibers resist rotation (each fiber is a zero-length spring per axis, Eq. 6): the free part
 * lags the support's rotation by the order of its own displacement, and the support carries a
 * moment. What the fiber model is, tested so that a change to it is seen (README, "Two models"). */
START_TEST(fibers_lag_a_rotation)
{
    double deviation, reaction;
    turn_support(FBF_MODEL_FIBERS, FBF_VOLUME_PAPER, &deviation, &reaction);
    ck_assert_msg(deviation > 0.3, "fibers: deviation %.3e of the rotation", deviation);
    ck_assert_msg(reaction > 1e-3, "fibers: reactions %.3e of the load scale", reaction);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The stiffness itself.
 */

/* K is symmetric after symmetrising (src/elastic.h); what was dropped, the collocation's
 * asymmetry, falls with refinement, as do the rigid modes' residuals before projecting. */
START_TEST(asymmetry_falls_with_refinement)
{
    double last_asym = 1.0, last_rigid = 1.0;
    int sub;
    for (sub = 1; sub <= (TEST_LIGHT ? 2 : 3); sub++) {
        fbf_mesh m;
        fbf__elastic_report rep;
        double *K = NULL;
        int i, j, n;
        ck_assert_int_eq(fbf_mesh_icosphere(sub, 1.0, NULL, &m), FBF_OK);
        n = 3 * m.vertex_count;
        ck_assert_int_eq(fbf__elastic_stiffness(m.vertex_count, m.positions, m.triangle_count,
                                                m.triangles, 2.0, 0.5, NULL, &K, &rep),
                         FBF_OK);
        for (i = 0; i < n; i++)
            for (j = 0; j < i; j++) ck_assert(K[(size_t)i * n + j] == K[(size_t)j * n + i]);
        ck_assert_msg(rep.asymmetry < last_asym && rep.rigid < last_rigid,
                      "%d vertices: asymmetry %.3e, rigid %.3e", m.vertex_count, rep.asymmetry,
                      rep.rigid);
        last_asym = rep.asymmetry;
        last_rigid = rep.rigid;
        free(K);
        fbf_mesh_free(&m);
    }
    ck_assert_msg(last_asym < 0.05, "asymmetry %.3e", last_asym);
}
END_TEST

/* A uniform strain with a volume change at nu = 0.3 (E = 1): u = eps x, sigma = 2 mu eps +
 * lambda tr(eps) I. */
static const double compressible_eps[3][3] = {
    {0.03, 0.01, 0.0}, {0.01, 0.02, 0.005}, {0.0, 0.005, -0.01}};

static void compressible_field(const double x[3], double mu, double u[3], double sigma[3][3])
{
    const double nu = 0.3, lambda = 2.0 * mu * nu / (1.0 - 2.0 * nu), tr = 0.04;
    int i, k;
    for (i = 0; i < 3; i++) {
        u[i] = 0.0;
        for (k = 0; k < 3; k++) {
            u[i] += compressible_eps[i][k] * x[k];
            sigma[i][k] = 2.0 * mu * compressible_eps[i][k] + (i == k ? lambda * tr : 0.0);
        }
    }
}

/* The kernels hold for 0 <= nu < 0.5 too (the body takes 0.5 only: fiberfluid.h): at nu = 0.3
 * the compressible field satisfies K u = M t to a residual that falls with refinement (3.8e-2,
 * 1.5e-2 at 42, 162 vertices). */
START_TEST(compressible_kernels_hold)
{
    const double nu = 0.3, mu = 1.0 / (2.0 * (1.0 + nu));
    double last = 1.0;
    int sub;
    for (sub = 1; sub <= 2; sub++) {
        fbf_mesh m;
        fbf__elastic_report rep;
        double *K = NULL, *u, *F, *Fv, rn = 0.0, fn = 0.0;
        int N, n, i, d, r, c;
        ck_assert_int_eq(fbf_mesh_icosphere(sub, 1.0, NULL, &m), FBF_OK);
        N = m.vertex_count;
        n = 3 * N;
        ck_assert_int_eq(fbf__elastic_stiffness(N, m.positions, m.triangle_count, m.triangles,
                                                1.0, nu, NULL, &K, &rep), FBF_OK);
        u = calloc((size_t)n, sizeof *u);
        F = calloc((size_t)n, sizeof *F);
        Fv = calloc((size_t)n, sizeof *Fv);
        ck_assert(u && F && Fv);
        nodal_forces(&m, compressible_field, mu, Fv); /* F = M t, xyz per vertex */
        for (i = 0; i < N; i++) {
            double ui[3], sig[3][3];
            compressible_field(m.positions + 3 * i, mu, ui, sig);
            for (d = 0; d < 3; d++) {
                u[i + d * N] = ui[d]; /* the paper's order: i + d N */
                F[i + d * N] = Fv[3 * i + d];
            }
        }
        for (r = 0; r < n; r++) {
            double sum = 0.0;
            for (c = 0; c < n; c++) sum += K[(size_t)r * n + c] * u[c];
            rn += (sum - F[r]) * (sum - F[r]);
            fn += F[r] * F[r];
        }
        ck_assert_msg(sqrt(rn / fn) < last, "nu = 0.3, %d vertices: residual %.3e", N,
                      sqrt(rn / fn));
        last = sqrt(rn / fn);
        free(K);
        free(u);
        free(F);
        free(Fv);
        fbf_mesh_free(&m);
    }
    ck_assert_msg(last < 0.02, "nu = 0.3: residual %.3e at 162 vertices", last);
}
END_TEST

/* Linear in E: K of 2 E is twice K of E, to rounding. */
START_TEST(stiffness_scales_with_the_modulus)
{
    fbf_mesh m;
    fbf__elastic_report rep;
    double *K1 = NULL, *K2 = NULL, worst = 0.0, size = 0.0;
    size_t i, n2;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    n2 = (size_t)9 * m.vertex_count * m.vertex_count;
    ck_assert_int_eq(fbf__elastic_stiffness(m.vertex_count, m.positions, m.triangle_count,
                                            m.triangles, 1.0, 0.5, NULL, &K1, &rep), FBF_OK);
    ck_assert_int_eq(fbf__elastic_stiffness(m.vertex_count, m.positions, m.triangle_count,
                                            m.triangles, 2.0, 0.5, NULL, &K2, &rep), FBF_OK);
    for (i = 0; i < n2; i++) {
        worst = fmax(worst, fabs(K2[i] - 2.0 * K1[i]));
        size = fmax(size, fabs(K1[i]));
    }
    ck_assert_msg(worst <= 1e-12 * size, "K(2E) - 2 K(E): %.3e of %.3e", worst, size);
    free(K1);
    free(K2);
    fbf_mesh_free(&m);
}
END_TEST

/* Kelvin's U is symmetric and T at r along n is -3 r r / (4 pi r^2) at nu = 0.5. */
START_TEST(kelvin_kernels)
{
    const double r[3] = {0.0, 0.0, 2.0}, n[3] = {0.0, 0.0, 1.0};
    double U[3][3], T[3][3];
    fbf__kelvin(r, n, 1.0, 0.5, U, T);
    ck_assert_double_eq_tol(U[0][0], 1.0 / (8.0 * PI * 2.0), 1e-15);
    ck_assert_double_eq_tol(U[2][2], 2.0 / (8.0 * PI * 2.0), 1e-15);
    ck_assert_double_eq_tol(T[2][2], -3.0 / (4.0 * PI * 4.0), 1e-15);
    ck_assert_double_eq_tol(T[0][0], 0.0, 1e-15);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Refusals and the body around the model.
 */

static fbf_status create_with(fbf_body_def def, char *err, size_t size)
{
    fbf_body *b = NULL;
    fbf_status st = fbf_body_create_ex(&def, &b, err, size);
    fbf_body_destroy(b);
    return st;
}

START_TEST(bad_definitions_refused)
{
    fbf_mesh m;
    fbf_body_def def;
    char err[256];
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    def = test_def_for_mesh(&m);
    def.model = FBF_MODEL_ELASTIC;
    def.poisson_ratio = 0.3;
    ck_assert_int_eq(create_with(def, err, sizeof err), FBF_E_UNSUPPORTED);
    ck_assert_ptr_nonnull(strstr(err, "poisson_ratio"));
    def.poisson_ratio = 0.5;
    def.elastic_modulus = -1.0;
    ck_assert_int_eq(create_with(def, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(err, "elastic_modulus"));
    def.elastic_modulus = NAN;
    ck_assert_int_eq(create_with(def, err, sizeof err), FBF_E_NOT_FINITE);
    def.elastic_modulus = 1.0;
    def.mode = FBF_MODE_NONLINEAR;
    ck_assert_int_eq(create_with(def, err, sizeof err), FBF_E_UNSUPPORTED);
    ck_assert_ptr_nonnull(strstr(err, "linear"));
    def.mode = FBF_MODE_LINEAR;
    def.solver = FBF_SOLVER_BLOCK;
    ck_assert_int_eq(create_with(def, err, sizeof err), FBF_E_UNSUPPORTED);
    ck_assert_ptr_nonnull(strstr(err, "DENSE_LU"));
    def.solver = FBF_SOLVER_AUTO;
    def.fiber_cutoff = 0.5;
    ck_assert_int_eq(create_with(def, err, sizeof err), FBF_E_UNSUPPORTED);
    def.fiber_cutoff = 0.0;
    def.model = (fbf_model)7;
    ck_assert_int_eq(create_with(def, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(err, "fbf_model"));
    def.model = FBF_MODEL_ELASTIC;
    ck_assert_int_eq(create_with(def, err, sizeof err), FBF_OK);
    fbf_mesh_free(&m);
}
END_TEST

/* One fixed vertex holds the fibers but not the solid, which turns freely about it: the step
 * says so and the body stays as it was. */
START_TEST(unheld_rotation_refused)
{
    sphere s;
    double before[3 * 42], after[3 * 42];
    const double g[3] = {1.0, 0.0, -1.0};
    sphere_make(&s, 1, 1.0);
    ck_assert_int_eq(fbf_body_fix(s.b, 0, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_density(s.b, 1.0), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(s.b, g), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(s.b, before), FBF_OK);
    ck_assert_int_eq(fbf_body_step(s.b, 1), FBF_E_SINGULAR);
    ck_assert_ptr_nonnull(strstr(fbf_body_get_last_error(s.b), "turn"));
    ck_assert_int_eq(fbf_body_get_positions(s.b, after), FBF_OK);
    ck_assert_mem_eq(before, after, sizeof before);
    sphere_free(&s);
}
END_TEST

/* A clone shares the model's stiffness and steps bit for bit as the original. */
START_TEST(clone_steps_as_the_original)
{
    sphere s;
    fbf_body *c = NULL;
    double u[3 * 162], v[3 * 162];
    const double g[3] = {0.0, 0.0, -1.0};
    int i;
    sphere_make(&s, 2, 1.0);
    for (i = 0; i < s.m.vertex_count; i++)
        if (s.m.positions[3 * i + 2] > 0.8) ck_assert_int_eq(fbf_body_fix(s.b, i, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_density(s.b, 0.1), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(s.b, g), FBF_OK);
    ck_assert_int_eq(fbf_body_clone(s.b, &c), FBF_OK);
    ck_assert_int_eq(fbf_body_step(s.b, 2), FBF_OK);
    ck_assert_int_eq(fbf_body_step(c, 2), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(s.b, u), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(c, v), FBF_OK);
    ck_assert_mem_eq(u, v, sizeof u);
    ck_assert_int_eq(fbf_body_get_fiber_count(c), 0);
    fbf_body_destroy(c);
    sphere_free(&s);
}
END_TEST

/* Hung by its cap under gravity, the reactions balance the load rho g h_i S_i (the fluid's,
 * Eq. 4: the weight of the polyhedron to 1.5 % at 162 vertices, S_i being the paper's scaled
 * vertex areas) and the volume is kept. */
START_TEST(hung_sphere_balances_its_weight)
{
    sphere s;
    double r[3 * 162], sum = 0.0;
    const double g[3] = {0.0, 0.0, -1.0};
    int i;
    sphere_make(&s, 2, 1.0);
    for (i = 0; i < s.m.vertex_count; i++)
        if (s.m.positions[3 * i + 2] >= 0.8) ck_assert_int_eq(fbf_body_fix(s.b, i, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_density(s.b, 0.01), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(s.b, g), FBF_OK);
    ck_assert_int_eq(fbf_body_step(s.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_reactions(s.b, r), FBF_OK);
    for (i = 0; i < s.m.vertex_count; i++) sum += r[3 * i + 2];
    ck_assert_msg(fabs(-sum / (0.01 * fbf_body_get_rest_volume(s.b)) - 1.0) < 0.02,
                  "reactions %.6g, weight %.6g", -sum, 0.01 * fbf_body_get_rest_volume(s.b));
    ck_assert_double_eq_tol(fbf_body_get_volume(s.b), fbf_body_get_rest_volume(s.b), 1e-12);
    sphere_free(&s);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The machinery around the factor: drag frames from columns, new fixes as rows, grabs, tools.
 */

/* A 162 (642 outside the sanitizers) sphere hung by its cap z >= 0.8, factored by one step of
 * a small gravity load. */
static void hung_sphere(sphere *s, int subdivisions)
{
    const double g[3] = {0.0, 0.0, -1.0};
    int i;
    sphere_make(s, subdivisions, 1.0);
    for (i = 0; i < s->m.vertex_count; i++)
        if (s->m.positions[3 * i + 2] >= 0.8)
            ck_assert_int_eq(fbf_body_fix(s->b, i, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_density(s->b, 0.001), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(s->b, g), FBF_OK);
}

static double largest_difference(const double *a, const double *b, int count, double *size)
{
    double worst = 0.0;
    int k;
    *size = 0.0;
    for (k = 0; k < count; k++) {
        worst = fmax(worst, fabs(a[k] - b[k]));
        *size = fmax(*size, fabs(b[k]));
    }
    return worst;
}

/* A drag after the factorization (forces on two vertices, nothing else changed) is a combination
 * of the factor's response columns, and equals the same loads solved directly by a body that
 * had them before its first step; a fix made after the factorization is a constraint row on it
 * (no refactorization), and equals the body that had the fix from the start. */
START_TEST(columns_and_rows_equal_direct_solves)
{
    const int sub = TEST_LIGHT ? 1 : 2, v1 = 3, v2 = 17, extra = 20;
    const double f1[3] = {0.002, 0.0, -0.001}, f2[3] = {0.0, -0.003, 0.001};
    sphere a, b;
    fbf_step_stats st;
    double *ua, *ub, size, diff;
    int N;
    hung_sphere(&a, sub);
    hung_sphere(&b, sub);
    N = a.m.vertex_count;
    ua = calloc(3 * (size_t)N, sizeof *ua);
    ub = calloc(3 * (size_t)N, sizeof *ub);
    ck_assert(ua && ub);
    ck_assert_int_eq(fbf_body_step(a.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_set_force(a.b, v1, f1), FBF_OK);
    ck_assert_int_eq(fbf_body_set_force(a.b, v2, f2), FBF_OK);
    ck_assert_int_eq(fbf_body_step(a.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_stats(a.b, &st), FBF_OK);
    ck_assert_int_ge(st.column_solves, 1);
    ck_assert_int_eq(fbf_body_set_force(b.b, v1, f1), FBF_OK);
    ck_assert_int_eq(fbf_body_set_force(b.b, v2, f2), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(a.b, ua), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(b.b, ub), FBF_OK);
    diff = largest_difference(ua, ub, 3 * N, &size);
    ck_assert_msg(diff <= 1e-10 * size, "drag from columns: %.3e of %.3e", diff, size);
    /* a new fix, held where the vertex is now, on both */
    ck_assert_int_eq(fbf_body_fix(a.b, extra, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_density(a.b, 0.002), FBF_OK);
    ck_assert_int_eq(fbf_body_step(a.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_stats(a.b, &st), FBF_OK);
    ck_assert_int_eq(st.refactorizations, 0);
    ck_assert_int_eq(fbf_body_fix(b.b, extra, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_refactor(b.b), FBF_OK);
    ck_assert_int_eq(fbf_body_set_density(b.b, 0.002), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(a.b, ua), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(b.b, ub), FBF_OK);
    diff = largest_difference(ua, ub, 3 * N, &size);
    ck_assert_msg(diff <= 1e-9 * size, "new fix as a row: %.3e of %.3e", diff, size);
    free(ua);
    free(ub);
    sphere_free(&a);
    sphere_free(&b);
}
END_TEST

/* A grab drags the hung solid: the patch goes where it is moved, and the grab pulls the body
 * along the move (its force, the patch's supports' reactions, through the coupled rows). */
START_TEST(grab_drags_the_solid)
{
    sphere s;
    const double point[3] = {0.0, 0.0, -1.0}, move[3] = {0.0, 0.02, -0.01};
    double force[3], *u;
    int id, verts[64], count, k;
    hung_sphere(&s, TEST_LIGHT ? 1 : 2);
    u = calloc(3 * (size_t)s.m.vertex_count, sizeof *u);
    ck_assert_ptr_nonnull(u);
    ck_assert_int_eq(fbf_body_step(s.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_grab(s.b, point, 0.3, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(s.b, id, move), FBF_OK);
    ck_assert_int_eq(fbf_body_step(s.b, 2), FBF_OK);
    ck_assert_int_eq(fbf_body_get_grab_force(s.b, id, force), FBF_OK);
    ck_assert_msg(force[1] > 0.0 && force[2] < 0.0, "grab force %g %g %g", force[0], force[1],
                  force[2]);
    ck_assert_int_eq(fbf_body_get_grab_vertices(s.b, id, 64, verts, NULL, &count), FBF_OK);
    ck_assert_int_ge(count, 1);
    ck_assert_int_eq(fbf_body_get_displacements(s.b, u), FBF_OK);
    ck_assert_msg(u[3 * verts[0] + 1] > 0.01, "the patch moved by %g in y", u[3 * verts[0] + 1]);
    for (k = 0; k < 3; k++) ck_assert(isfinite(force[k]));
    free(u);
    sphere_free(&s);
}
END_TEST

/* The sphere between two frictionless plates, held by its symmetry planes (the vertices on
 * x = 0 in x, on y = 0 in y: they slide on the plates, tools pushing their free axes): the
 * plates' forces are equal and opposite, no vertex is past a plate, and the force grows as
 * delta^1.4..1.8 from delta/R = 0.05 to 0.2 (FEM: 1.53-1.55; the FEM values are
 * tests/test_fem.c's). */
START_TEST(sphere_between_plates)
{
    const int sub = TEST_LIGHT ? 2 : 3;
    const double deltas[2] = {0.05, 0.2};
    fbf_tool_def td = fbf_default_tool_def();
    double F[2], *x;
    sphere s;
    int top, bottom, i, k;
    sphere_make(&s, sub, 1.0);
    x = calloc(3 * (size_t)s.m.vertex_count, sizeof *x);
    ck_assert_ptr_nonnull(x);
    for (i = 0; i < s.m.vertex_count; i++) {
        const double *p = s.m.positions + 3 * i;
        const unsigned axes = (fabs(p[0]) < 1e-12 ? FBF_AXIS_X : 0u) |
                              (fabs(p[1]) < 1e-12 ? FBF_AXIS_Y : 0u);
        if (axes) ck_assert_int_eq(fbf_body_fix(s.b, i, axes), FBF_OK);
    }
    td.position[2] = 1.0;
    td.rotation[0] = 1.0; /* turned about x: the solid z >= 1 */
    td.rotation[3] = 0.0;
    ck_assert_int_eq(fbf_body_add_tool(s.b, &td, &top), FBF_OK);
    td.position[2] = -1.0;
    td.rotation[0] = 0.0;
    td.rotation[3] = 1.0;
    ck_assert_int_eq(fbf_body_add_tool(s.b, &td, &bottom), FBF_OK);
    for (k = 0; k < 2; k++) {
        const double pt[3] = {0.0, 0.0, 1.0 - deltas[k] / 2}, pb[3] = {0.0, 0.0, -pt[2]};
        const double qt[4] = {1.0, 0.0, 0.0, 0.0}, qb[4] = {0.0, 0.0, 0.0, 1.0};
        fbf_tool_contact ct, cb;
        ck_assert_int_eq(fbf_body_set_tool_pose(s.b, top, pt, qt), FBF_OK);
        ck_assert_int_eq(fbf_body_set_tool_pose(s.b, bottom, pb, qb), FBF_OK);
        ck_assert_int_eq(fbf_body_step(s.b, 1), FBF_OK);
        ck_assert_int_eq(fbf_body_get_tool_contact(s.b, top, &ct), FBF_OK);
        ck_assert_int_eq(fbf_body_get_tool_contact(s.b, bottom, &cb), FBF_OK);
        ck_assert_double_eq_tol(ct.force[2], -cb.force[2], 1e-9 * fabs(ct.force[2]));
        F[k] = ct.force[2];
        ck_assert_int_eq(fbf_body_get_positions(s.b, x), FBF_OK);
        for (i = 0; i < s.m.vertex_count; i++)
            ck_assert(fabs(x[3 * i + 2]) <= pt[2] + 1e-9);
    }
    {
        const double exponent = log(F[1] / F[0]) / log(deltas[1] / deltas[0]);
        ck_assert_msg(F[0] > 0.0 && exponent >= 1.4 && exponent <= 1.8,
                      "plates: F %g, %g, exponent %.3f", F[0], F[1], exponent);
    }
    free(x);
    sphere_free(&s);
}
END_TEST

/* A sticking tool drags what it touches: the hung solid's bottom pressed by a plane that then
 * slides along x follows it (its vertex moves most of the slide), where a frictionless plane
 * slides past (the vertex moves little along x). */
static double slide_under(fbf_friction friction)
{
    sphere s;
    fbf_tool_def td = fbf_default_tool_def();
    const double press[3] = {0.0, 0.0, -0.98}, slid[3] = {0.02, 0.0, -0.98};
    const double q[4] = {0.0, 0.0, 0.0, 1.0};
    double u[3 * 162];
    int id, bottom = 0, i;
    hung_sphere(&s, 2);
    for (i = 0; i < s.m.vertex_count; i++)
        if (s.m.positions[3 * i + 2] < s.m.positions[3 * bottom + 2]) bottom = i;
    td.position[2] = -1.0; /* the solid z <= -1: touching the bottom pole */
    td.friction = friction;
    ck_assert_int_eq(fbf_body_add_tool(s.b, &td, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_set_tool_pose(s.b, id, press, q), FBF_OK);
    ck_assert_int_eq(fbf_body_step(s.b, 2), FBF_OK);
    ck_assert_int_eq(fbf_body_set_tool_pose(s.b, id, slid, q), FBF_OK);
    ck_assert_int_eq(fbf_body_step(s.b, 4), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(s.b, u), FBF_OK);
    ck_assert_msg(u[3 * bottom + 2] > 0.015, "pressed up by %g", u[3 * bottom + 2]);
    sphere_free(&s);
    return u[3 * bottom];
}

START_TEST(sticking_tool_drags)
{
    const double stuck = slide_under(FBF_FRICTION_STICK), free = slide_under(FBF_FRICTION_NONE);
    ck_assert_msg(stuck > 0.015 && fabs(free) < 0.5 * stuck, "slid 0.02: the pole moved %g "
                  "stuck, %g frictionless", stuck, free);
}
END_TEST

/* Surface tension is a membrane on the solid (Eq. 7's edge springs): the hung sphere sags less
 * with it, and its change refactors; young[] is the fibers' and is refused, the body as it was. */
START_TEST(membrane_and_young)
{
    sphere s;
    const double young[3] = {2.0, 2.0, 2.0}, down[3] = {0.0, 0.0, -1.0};
    double u[3 * 162], plain, stiffer;
    int bottom = 0, i;
    hung_sphere(&s, 2);
    for (i = 0; i < s.m.vertex_count; i++)
        if (s.m.positions[3 * i + 2] < s.m.positions[3 * bottom + 2]) bottom = i;
    ck_assert_int_eq(fbf_body_step(s.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(s.b, u), FBF_OK);
    plain = u[3 * bottom + 2];
    ck_assert_int_eq(fbf_body_set_young(s.b, young), FBF_E_UNSUPPORTED);
    ck_assert_ptr_nonnull(strstr(fbf_body_get_last_error(s.b), "elastic_modulus"));
    ck_assert_int_eq(fbf_body_reset(s.b), FBF_OK);
    ck_assert_int_eq(fbf_body_set_surface_tension(s.b, 0.5), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(s.b, down), FBF_OK);
    ck_assert_int_eq(fbf_body_step(s.b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(s.b, u), FBF_OK);
    stiffer = u[3 * bottom + 2];
    ck_assert_msg(plain < 0.0 && stiffer < 0.0 && fabs(stiffer) < 0.9 * fabs(plain),
                  "sag %g without, %g with the membrane", plain, stiffer);
    sphere_free(&s);
}
END_TEST

/* Every allocation of an elastic body's life may fail (its boundary-element matrices, K, the
 * system, a clone, a step): the call gives FBF_E_NOMEM and nothing leaks. */
static fbf_status elastic_life(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    const fbf_mesh *m = ctx;
    const double g[3] = {0.0, 0.0, -1.0};
    fbf_body_def def = test_def_for_mesh(m);
    fbf_body *b = NULL, *copy = NULL;
    fbf_status st;
    int i;
    (void)state;
    def.model = FBF_MODEL_ELASTIC;
    def.density = 0.01;
    def.allocator = a;
    if ((st = fbf_body_create(&def, &b)) != FBF_OK) return st;
    for (i = 0; i < m->vertex_count && st == FBF_OK; i++)
        if (m->positions[3 * i + 2] >= 0.8) st = fbf_body_fix(b, i, FBF_AXIS_ALL);
    if (st == FBF_OK) st = fbf_body_set_acceleration(b, g);
    if (st == FBF_OK) st = fbf_body_step(b, 1);
    if (st == FBF_OK) st = fbf_body_clone(b, &copy);
    if (st == FBF_OK) st = fbf_body_step(copy, 1);
    fbf_body_destroy(copy);
    fbf_body_destroy(b);
    return st;
}

START_TEST(allocations)
{
    fbf_mesh m;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_gt(for_each_failing_allocation(elastic_life, &m, 400), 10);
    fbf_mesh_free(&m);
}
END_TEST

Suite *elastic_suite(void)
{
    Suite *s = suite_create("elastic");
    TCase *t = tcase_create("manufactured");
    tcase_set_timeout(t, 600);
    tcase_add_test(t, kelvin_field_converges);
    tcase_add_test(t, uniform_deviatoric_strain);
    tcase_add_test(t, rigid_motion_followed_to_rounding);
    suite_add_tcase(s, t);
    t = tcase_create("objectivity");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, rotation_of_the_support_moves_the_solid_rigidly);
    tcase_add_test(t, fibers_lag_a_rotation);
    suite_add_tcase(s, t);
    t = tcase_create("stiffness");
    tcase_set_timeout(t, 300);
    tcase_add_test(t, asymmetry_falls_with_refinement);
    tcase_add_test(t, stiffness_scales_with_the_modulus);
    tcase_add_test(t, compressible_kernels_hold);
    tcase_add_test(t, kelvin_kernels);
    suite_add_tcase(s, t);
    t = tcase_create("body");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, bad_definitions_refused);
    tcase_add_test(t, unheld_rotation_refused);
    tcase_add_test(t, clone_steps_as_the_original);
    tcase_add_test(t, hung_sphere_balances_its_weight);
    tcase_add_test(t, membrane_and_young);
    tcase_add_test(t, allocations);
    suite_add_tcase(s, t);
    t = tcase_create("machinery");
    tcase_set_timeout(t, 300);
    tcase_add_test(t, columns_and_rows_equal_direct_solves);
    tcase_add_test(t, grab_drags_the_solid);
    tcase_add_test(t, sphere_between_plates);
    tcase_add_test(t, sticking_tool_drags);
    suite_add_tcase(s, t);
    return s;
}
