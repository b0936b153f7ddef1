/* Issue 12, rigid tools: the sphere squeezed between two plates and released (every solver,
 * both modes, both volume schemes), the balance of the contact forces, one contact against the
 * prescribed displacement it amounts to, the tools' signed distances against closed forms (the
 * internal fbf__tool_distance of src/tool.h), bad input that changes nothing, and a spherical
 * probe that indents the body and leaves it. */
#include "helpers.h"
#include "suites.h"

#include "body.h" /* the press's column store (b->columns: its solves and pins) */
#include "tool.h"

#include <fiberfluid/paper.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static const fbf_solver all_solvers[4] = {FBF_SOLVER_DENSE_LU, FBF_SOLVER_BLOCK,
                                          FBF_SOLVER_SPARSE, FBF_SOLVER_SPARSE_LU};

static const double identity_rot[4] = {0.0, 0.0, 0.0, 1.0};
static const double flip_x_rot[4] = {1.0, 0.0, 0.0, 0.0}; /* 180 degrees about x */

/* ---------------------------------------------------------------------------------------------
 * Meshes, bodies and tools.
 */

static void sphere_mesh(fbf_mesh *m)
{
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, m), FBF_OK);
    ck_assert_int_eq(m->vertex_count, 162);
}

static fbf_body *create(const fbf_body_def *def)
{
    fbf_body *b = NULL;
    char err[256] = "";
    fbf_status st = fbf_body_create_ex(def, &b, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "create: %s (%s)", fbf_status_string(st), err);
    return b;
}

static void step_ok(fbf_body *b, const char *what)
{
    fbf_status st = fbf_body_step(b, 1);
    ck_assert_msg(st == FBF_OK, "%s: step: %s (%s)", what, fbf_status_string(st),
                  fbf_body_last_error(b));
}

static int add_plane(fbf_body *b, double z, const double rot[4])
{
    fbf_tool_def td = fbf_default_tool_def();
    int id = -1;
    fbf_status st;
    td.shape = FBF_TOOL_PLANE;
    td.position[2] = z;
    memcpy(td.rotation, rot, sizeof td.rotation);
    st = fbf_body_add_tool(b, &td, &id);
    ck_assert_msg(st == FBF_OK, "add plane: %s (%s)", fbf_status_string(st),
                  fbf_body_last_error(b));
    ck_assert_int_ge(id, 0);
    return id;
}

static void set_pose(fbf_body *b, int id, double x, double y, double z, const double rot[4])
{
    const double p[3] = {x, y, z};
    ck_assert_int_eq(fbf_body_set_tool_pose(b, id, p, rot), FBF_OK);
}

static fbf_tool_contact contact_of(const fbf_body *b, int id)
{
    fbf_tool_contact c;
    ck_assert_int_eq(fbf_body_get_tool_contact(b, id, &c), FBF_OK);
    return c;
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static double max_abs(const double *v, int n)
{
    double m = 0.0;
    int i;
    for (i = 0; i < n; i++) m = fmax(m, fabs(v[i]));
    return m;
}

/* mirror[i]: the vertex at (x, y, -z) of vertex i, or -1. */
static void mirror_map(const fbf_mesh *m, int *mirror)
{
    int i, j, found = 0;
    for (i = 0; i < m->vertex_count; i++) {
        const double *p = m->positions + 3 * i;
        mirror[i] = -1;
        for (j = 0; j < m->vertex_count; j++) {
            const double *q = m->positions + 3 * j;
            if (fabs(q[0] - p[0]) < 1e-9 && fabs(q[1] - p[1]) < 1e-9 &&
                fabs(q[2] + p[2]) < 1e-9)
                mirror[i] = j;
        }
        found += mirror[i] >= 0;
    }
    ck_assert_int_eq(found, m->vertex_count); /* the icosphere is symmetric in z */
}

/* The plates' sphere: Y = gamma = 3, no gravity, the equator (|z| < 1e-9) fixed in all axes,
 * the lower plate (solid z <= -1) and the upper one (rotated 180 degrees about x: solid z >= 1). */
/* The boundary condition of the plates' bodies (a test may set it before it builds them). */
static fbf_bc plates_bc = FBF_BC_ELIMINATE;

static fbf_body *plates_body(const fbf_mesh *m, fbf_solver solver, fbf_mode mode,
                             fbf_volume volume, int *lower, int *upper)
{
    fbf_body_def def = test_sphere_def(m, mode);
    fbf_body *b;
    int i, fixed = 0;
    def.density = 0.0;
    def.solver = solver;
    def.volume = volume;
    def.bc = plates_bc;
    b = create(&def);
    for (i = 0; i < m->vertex_count; i++)
        if (fabs(m->positions[3 * i + 2]) < 1e-9) {
            ck_assert_int_eq(fbf_body_fix(b, i, FBF_AXIS_ALL), FBF_OK);
            fixed++;
        }
    ck_assert_int_gt(fixed, 3);
    *lower = add_plane(b, -1.0, identity_rot);
    *upper = add_plane(b, 1.0, flip_x_rot);
    return b;
}

/* After a step with the plates at -top and top: nobody beyond a plate by more than 1e-9, the two
 * forces equal and opposite to 1e-9 relative, the upper one along +z; with `squeezed`, both
 * plates push (active > 0). Returns the upper plate's force along z. */
static double check_plates(const fbf_body *b, int lower, int upper, double top, int squeezed,
                           const char *what)
{
    const int N = fbf_body_vertex_count(b);
    double x[3 * 162], sum[3], fu;
    fbf_tool_contact cl = contact_of(b, lower), cu = contact_of(b, upper);
    int i, d;
    ck_assert_int_eq(N, 162);
    ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
    for (i = 0; i < N; i++) {
        ck_assert_msg(x[3 * i + 2] <= top + 1e-9 && x[3 * i + 2] >= -top - 1e-9,
                      "%s: vertex %d at z = %.17g beyond a plate at +-%.17g", what, i,
                      x[3 * i + 2], top);
    }
    for (d = 0; d < 3; d++) sum[d] = cl.force[d] + cu.force[d];
    fu = norm3(cu.force);
    ck_assert_msg(norm3(sum) <= 1e-9 * fu || (fu == 0.0 && norm3(cl.force) == 0.0),
                  "%s: plate forces (%g %g %g) and (%g %g %g) not opposite", what, cl.force[0],
                  cl.force[1], cl.force[2], cu.force[0], cu.force[1], cu.force[2]);
    if (squeezed) {
        ck_assert_msg(cl.active_vertices > 0 && cu.active_vertices > 0,
                      "%s: active %d %d", what, cl.active_vertices, cu.active_vertices);
        ck_assert_msg(cu.force[2] > 0.0 && fabs(cu.force[0]) <= 1e-12 * fu &&
                      fabs(cu.force[1]) <= 1e-12 * fu,
                      "%s: upper plate force (%g %g %g) not along +z", what, cu.force[0],
                      cu.force[1], cu.force[2]);
    }
    return cu.force[2];
}

/* Displacements mirror in z: u_mirror(i) = (ux, uy, -uz) of i, to 1e-9. */
static void check_mirror(const fbf_body *b, const int *mirror, const char *what)
{
    double u[3 * 162];
    int i;
    ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
    for (i = 0; i < 162; i++) {
        const double *a = u + 3 * i, *c = u + 3 * mirror[i];
        ck_assert_msg(fabs(a[0] - c[0]) <= 1e-9 && fabs(a[1] - c[1]) <= 1e-9 &&
                      fabs(a[2] + c[2]) <= 1e-9,
                      "%s: vertex %d (%g %g %g) and its mirror %d (%g %g %g)", what, i, a[0],
                      a[1], a[2], mirror[i], c[0], c[1], c[2]);
    }
}

/* Closes the plates from +-1 to +-0.5 in 10 steps and opens them to +-1.001 in 10 more,
 * checking each step; linear mode must come back to rest to rest_tol. */
static void squeeze_and_release(fbf_solver solver, fbf_mode mode, fbf_volume volume,
                                double rest_tol)
{
    fbf_mesh m = {0};
    int mirror[162], lower, upper, k;
    fbf_body *b;
    double V0, u[3 * 162], fz_prev = 0.0;
    char what[96];
    sphere_mesh(&m);
    mirror_map(&m, mirror);
    b = plates_body(&m, solver, mode, volume, &lower, &upper);
    V0 = fbf_body_rest_volume(b);
    for (k = 1; k <= 10; k++) {
        const double top = 1.0 - 0.05 * k;
        double fz;
        snprintf(what, sizeof what, "%s %s squeeze %d", fbf_solver_name(solver),
                 mode == FBF_MODE_LINEAR ? "linear" : "nonlinear", k);
        set_pose(b, lower, 0.0, 0.0, -top, identity_rot);
        set_pose(b, upper, 0.0, 0.0, top, flip_x_rot);
        step_ok(b, what);
        fz = check_plates(b, lower, upper, top, 1, what);
        ck_assert_msg(fz > fz_prev, "%s: plate force %g not above the last %g", what, fz,
                      fz_prev);
        fz_prev = fz;
        if (volume == FBF_VOLUME_EXACT)
            ck_assert_msg(fabs(fbf_body_volume(b) / V0 - 1.0) <= 1e-12, "%s: V/V0 - 1 = %g",
                          what, fbf_body_volume(b) / V0 - 1.0);
        if (mode == FBF_MODE_LINEAR) check_mirror(b, mirror, what);
    }
    for (k = 1; k <= 10; k++) {
        const double top = 0.5 + 0.0501 * k;
        snprintf(what, sizeof what, "%s %s release %d", fbf_solver_name(solver),
                 mode == FBF_MODE_LINEAR ? "linear" : "nonlinear", k);
        set_pose(b, lower, 0.0, 0.0, -top, identity_rot);
        set_pose(b, upper, 0.0, 0.0, top, flip_x_rot);
        step_ok(b, what);
        (void)check_plates(b, lower, upper, top, 0, what);
    }
    ck_assert_int_eq(contact_of(b, lower).active_vertices, 0);
    ck_assert_int_eq(contact_of(b, upper).active_vertices, 0);
    ck_assert_msg(norm3(contact_of(b, upper).force) == 0.0, "%s: force left on the open plate",
                  what);
    if (mode == FBF_MODE_LINEAR) {
        ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
        ck_assert_msg(max_abs(u, 3 * 162) <= rest_tol, "%s: |u| = %g after release (> %g)",
                      what, max_abs(u, 3 * 162), rest_tol);
    }
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}

/* ---------------------------------------------------------------------------------------------
 * The plates.
 */

/* Pins, for every available solver in linear mode: no vertex beyond a plate, equal and opposite
 * plate forces that grow with the squeeze, the upper one along +z, the exact volume, mirror
 * symmetry in z, and a release that frees every contact and returns to rest. */
START_TEST(plates_squeeze_and_release)
{
    int s;
    for (s = 0; s < 4; s++)
        if (test_solver_or_skip(all_solvers[s]))
            squeeze_and_release(all_solvers[s], FBF_MODE_LINEAR, FBF_VOLUME_EXACT, 1e-9);
}
END_TEST

/* Pins the same in nonlinear mode (every available solver): no penetration, equal and opposite
 * forces, exact volume, every contact released at the end. */
START_TEST(plates_squeeze_and_release_nonlinear)
{
    int s;
    for (s = 0; s < 4; s++)
        if (test_solver_or_skip(all_solvers[s]))
            squeeze_and_release(all_solvers[s], FBF_MODE_NONLINEAR, FBF_VOLUME_EXACT, 0.0);
}
END_TEST

/* Pins the same with the paper's penalty (FBF_BC_PENALTY) for the fixed equator, on every
 * solver: the contact works through the penalised factor too. */
START_TEST(plates_with_the_penalty)
{
    int s;
    plates_bc = FBF_BC_PENALTY;
    for (s = 0; s < 4; s++)
        if (test_solver_or_skip(all_solvers[s]))
            squeeze_and_release(all_solvers[s], FBF_MODE_LINEAR, FBF_VOLUME_EXACT, 1e-9);
    plates_bc = FBF_BC_ELIMINATE;
}
END_TEST

/* Pins that with the paper's (linear) volume row the linear squeeze is undone exactly: back to
 * rest to 1e-12. */
START_TEST(paper_volume_returns_exactly)
{
    squeeze_and_release(FBF_SOLVER_AUTO, FBF_MODE_LINEAR, FBF_VOLUME_PAPER, 1e-12);
}
END_TEST

/* Pins fbf_body_get_contact_forces against the tools' sums after the squeeze: each plate's force
 * is minus the sum of its vertices' forces, the total balances, and only the vertices on a plate
 * carry a force, along the plate's normal, pushing them away from it. */
START_TEST(contact_forces_balance)
{
    fbf_mesh m = {0};
    int lower, upper, k, i, d, on_top = 0, on_bottom = 0;
    fbf_body *b;
    double f[3 * 162], x[3 * 162], top_sum[3] = {0, 0, 0}, bottom_sum[3] = {0, 0, 0};
    double all[3] = {0, 0, 0}, tools[3], scale;
    fbf_tool_contact cl, cu;
    const double top = 0.5;
    sphere_mesh(&m);
    b = plates_body(&m, FBF_SOLVER_AUTO, FBF_MODE_LINEAR, FBF_VOLUME_EXACT, &lower, &upper);
    for (k = 1; k <= 10; k++) {
        set_pose(b, lower, 0.0, 0.0, -(1.0 - 0.05 * k), identity_rot);
        set_pose(b, upper, 0.0, 0.0, 1.0 - 0.05 * k, flip_x_rot);
        step_ok(b, "balance");
    }
    cl = contact_of(b, lower), cu = contact_of(b, upper);
    scale = norm3(cu.force);
    ck_assert(scale > 0.0);
    ck_assert_int_eq(fbf_body_get_contact_forces(b, f), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
    for (i = 0; i < 162; i++) {
        const double *fi = f + 3 * i, z = x[3 * i + 2], fn = norm3(fi);
        for (d = 0; d < 3; d++) all[d] += fi[d];
        if (fn == 0.0) continue;
        ck_assert_msg(fabs(fi[0]) <= 1e-12 * fn && fabs(fi[1]) <= 1e-12 * fn,
                      "vertex %d: force (%g %g %g) not along z", i, fi[0], fi[1], fi[2]);
        if (z > 0.0) {
            ck_assert_msg(fabs(z - top) <= 1e-9 && fi[2] < 0.0,
                          "vertex %d at z = %.17g: force %g (top plate at %g)", i, z, fi[2], top);
            for (d = 0; d < 3; d++) top_sum[d] += fi[d];
            on_top++;
        } else {
            ck_assert_msg(fabs(z + top) <= 1e-9 && fi[2] > 0.0,
                          "vertex %d at z = %.17g: force %g (bottom plate at %g)", i, z, fi[2],
                          -top);
            for (d = 0; d < 3; d++) bottom_sum[d] += fi[d];
            on_bottom++;
        }
    }
    ck_assert_int_eq(on_top, cu.active_vertices);
    ck_assert_int_eq(on_bottom, cl.active_vertices);
    for (d = 0; d < 3; d++) {
        tools[d] = cl.force[d] + cu.force[d];
        ck_assert_msg(fabs(all[d] + tools[d]) <= 1e-9 * scale, "axis %d: %g vs %g", d, all[d],
                      tools[d]);
        ck_assert_msg(fabs(top_sum[d] + cu.force[d]) <= 1e-9 * scale, "top axis %d: %g vs %g",
                      d, top_sum[d], cu.force[d]);
        ck_assert_msg(fabs(bottom_sum[d] + cl.force[d]) <= 1e-9 * scale,
                      "bottom axis %d: %g vs %g", d, bottom_sum[d], cl.force[d]);
    }
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Pins a HULL paddle (the 8 corners of the slab |x|, |y| <= 3, -1 <= z <= 0 of its frame, at the
 * lower plate's pose) against the PLANE it stands for: through the squeeze to +-0.75 and back to
 * +-1.001, the same displacements and plate forces to 1e-9, and no vertex inside it. */
START_TEST(hull_paddle_equals_plane)
{
    fbf_mesh m = {0};
    fbf_body *ref, *b;
    fbf_tool_def td = fbf_default_tool_def();
    double corners[24], ur[3 * 162], uh[3 * 162], diff, scale;
    int rl, ru, lower, upper, hull = -1, k, i, d;
    char what[64];
    for (k = 0; k < 8; k++)
        for (d = 0; d < 3; d++)
            corners[3 * k + d] = d < 2 ? ((k >> d & 1) ? 3.0 : -3.0) : ((k >> d & 1) ? 0.0 : -1.0);
    sphere_mesh(&m);
    ref = plates_body(&m, FBF_SOLVER_AUTO, FBF_MODE_LINEAR, FBF_VOLUME_EXACT, &rl, &ru);
    b = plates_body(&m, FBF_SOLVER_AUTO, FBF_MODE_LINEAR, FBF_VOLUME_EXACT, &lower, &upper);
    ck_assert_int_eq(fbf_body_remove_tool(b, lower), FBF_OK);
    td.shape = FBF_TOOL_HULL, td.points = corners, td.point_count = 8, td.position[2] = -1.0;
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &hull), FBF_OK);
    for (k = 1; k <= 10; k++) {
        const double top = k <= 5 ? 1.0 - 0.05 * k : 0.75 + 0.0502 * (k - 5);
        fbf_tool_contact cr, ch;
        snprintf(what, sizeof what, "hull paddle step %d (plates at +-%g)", k, top);
        set_pose(ref, rl, 0.0, 0.0, -top, identity_rot);
        set_pose(ref, ru, 0.0, 0.0, top, flip_x_rot);
        set_pose(b, hull, 0.0, 0.0, -top, identity_rot);
        set_pose(b, upper, 0.0, 0.0, top, flip_x_rot);
        step_ok(ref, what);
        step_ok(b, what);
        (void)check_plates(b, hull, upper, top, k <= 5, what);
        ck_assert_int_eq(fbf_body_get_displacements(ref, ur), FBF_OK);
        ck_assert_int_eq(fbf_body_get_displacements(b, uh), FBF_OK);
        diff = 0.0;
        for (i = 0; i < 3 * 162; i++) diff = fmax(diff, fabs(ur[i] - uh[i]));
        ck_assert_msg(diff <= 1e-9, "%s: max |u_hull - u_plane| = %g", what, diff);
        cr = contact_of(ref, rl), ch = contact_of(b, hull);
        scale = fmax(1.0, norm3(cr.force));
        ck_assert_msg(cr.active_vertices == ch.active_vertices &&
                      fabs(cr.force[2] - ch.force[2]) <= 1e-9 * scale,
                      "%s: hull %d vertices, force z %.17g; plane %d, %.17g", what,
                      ch.active_vertices, ch.force[2], cr.active_vertices, cr.force[2]);
    }
    ck_assert_int_eq(contact_of(b, hull).active_vertices, 0);
    fbf_body_destroy(ref);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * One contact is a prescribed normal displacement.
 */

static fbf_body_def one_contact_def(const fbf_mesh *m)
{
    fbf_body_def def = test_sphere_def(m, FBF_MODE_LINEAR);
    def.density = 0.0;
    def.volume = FBF_VOLUME_PAPER;
    def.stepping = FBF_STEPPING_EULER;
    def.bc = FBF_BC_ELIMINATE;
    return def;
}

/* Pins that a plane touching only the lowest vertex and pushing it up by 0.05 gives, to 1e-12,
 * the displacements of the same vertex fixed in z and moved by 0.05 (the tool constrains only
 * the normal, z, as the prescribed axis does), and a tool force equal to the reaction it needs. */
START_TEST(one_contact_equals_prescribed_displacement)
{
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *a, *p;
    fbf_tool_def td = fbf_default_tool_def();
    double ua[3 * 162], up[3 * 162], zmin = HUGE_VAL, scale, diff = 0.0, second = HUGE_VAL;
    const double push = 0.05, d3[3] = {0.0, 0.0, 0.05};
    fbf_tool_contact c;
    int low = -1, i, id = -1;
    sphere_mesh(&m);
    for (i = 0; i < m.vertex_count; i++)
        if (m.positions[3 * i + 2] < zmin) zmin = m.positions[3 * i + 2], low = i;
    for (i = 0; i < m.vertex_count; i++)
        if (i != low) second = fmin(second, m.positions[3 * i + 2]);
    ck_assert_double_eq_tol(zmin, -1.0, 1e-12);
    def = one_contact_def(&m);
    a = create(&def);
    p = create(&def);
    ck_assert_int_eq(test_fix_z_at_least(a, &m, 0.8 - 1e-9), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(p, &m, 0.8 - 1e-9), FBF_OK);

    td.position[2] = zmin - 1e-3;
    ck_assert_int_eq(fbf_body_add_tool(a, &td, &id), FBF_OK);
    set_pose(a, id, 0.0, 0.0, zmin + push, identity_rot);
    step_ok(a, "tool");
    c = contact_of(a, id);
    ck_assert_msg(c.active_vertices == 1, "the push touches %d vertices (next lowest z = %g)",
                  c.active_vertices, second);

    ck_assert_int_eq(fbf_body_fix(p, low, FBF_AXIS_Z), FBF_OK);
    ck_assert_int_eq(fbf_body_set_displacement(p, low, d3), FBF_OK);
    step_ok(p, "prescribed");

    ck_assert_int_eq(fbf_body_get_displacements(a, ua), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(p, up), FBF_OK);
    scale = max_abs(up, 3 * 162);
    ck_assert_double_eq_tol(ua[3 * low + 2], push, 1e-12);
    for (i = 0; i < 3 * 162; i++) diff = fmax(diff, fabs(ua[i] - up[i]));
    ck_assert_msg(diff <= 1e-12 * scale, "tool vs prescribed: max |du| = %g (scale %g)", diff,
                  scale);
    ck_assert_msg(c.force[2] < 0.0, "the body pushes the tool down: force z = %g", c.force[2]);
    ck_assert_double_eq_tol(fbf_body_pressure(a), fbf_body_pressure(p),
                            1e-12 * fmax(1.0, fabs(fbf_body_pressure(p))));
    fbf_body_destroy(a);
    fbf_body_destroy(p);
    fbf_mesh_free(&m);
}
END_TEST

/* Pins sticking friction: the one-contact case, then the sticking plate slides 0.03 along x: its
 * vertex goes with it, the same answer to 1e-12 as that vertex prescribed (0.03, 0, 0.05) in all
 * axes; a frictionless plate slides under it (the vertex stays at x = 0 by symmetry to 1e-6). */
static void slide(fbf_friction friction, double *u, int *low, double *sideways)
{
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *a;
    fbf_tool_def td = fbf_default_tool_def();
    double zmin = HUGE_VAL;
    int i, id = -1;
    sphere_mesh(&m);
    for (i = 0; i < m.vertex_count; i++)
        if (m.positions[3 * i + 2] < zmin) zmin = m.positions[3 * i + 2], *low = i;
    def = one_contact_def(&m);
    a = create(&def);
    ck_assert_int_eq(test_fix_z_at_least(a, &m, 0.8 - 1e-9), FBF_OK);
    td.position[2] = zmin - 1e-3;
    td.friction = friction;
    ck_assert_int_eq(fbf_body_add_tool(a, &td, &id), FBF_OK);
    set_pose(a, id, 0.0, 0.0, zmin + 0.05, identity_rot);
    step_ok(a, "press");
    set_pose(a, id, 0.03, 0.0, zmin + 0.05, identity_rot);
    step_ok(a, "slide");
    ck_assert_int_eq(contact_of(a, id).active_vertices, 1);
    *sideways = contact_of(a, id).force[0];
    ck_assert_int_eq(fbf_body_get_displacements(a, u), FBF_OK);
    fbf_body_destroy(a);
    fbf_mesh_free(&m);
}

START_TEST(sticking_vertex_follows_the_tool)
{
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *p;
    double us[3 * 162], uf[3 * 162], up[3 * 162], fs, ff, diff = 0.0;
    const double d3[3] = {0.03, 0.0, 0.05};
    int low, i;
    slide(FBF_FRICTION_STICK, us, &low, &fs);
    slide(FBF_FRICTION_NONE, uf, &low, &ff);
    sphere_mesh(&m);
    def = one_contact_def(&m);
    p = create(&def);
    ck_assert_int_eq(test_fix_z_at_least(p, &m, 0.8 - 1e-9), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(p, low, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_displacement(p, low, d3), FBF_OK);
    step_ok(p, "prescribed");
    ck_assert_int_eq(fbf_body_get_displacements(p, up), FBF_OK);
    for (i = 0; i < 3 * 162; i++) diff = fmax(diff, fabs(us[i] - up[i]));
    ck_assert_msg(diff <= 1e-12 * max_abs(up, 3 * 162), "stick vs prescribed: %g", diff);
    ck_assert_double_eq_tol(us[3 * low], 0.03, 1e-12);
    ck_assert_msg(fs < 0.0, "the body holds the plate back: force x %g", fs);
    ck_assert_double_le(fabs(uf[3 * low]), 1e-6);
    ck_assert_double_le(fabs(ff), 1e-9);
    fbf_body_destroy(p);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Shapes (src/tool.h directly).
 */

/* A tool as src/body_tools.c's place() makes it, at its def's pose. */
static void make_tool(fbf__tool *t, const fbf_tool_def *def, double *points, double size)
{
    memset(t, 0, sizeof *t);
    ck_assert_int_eq(fbf__tool_check(def, NULL, 0), FBF_OK);
    t->def = *def;
    t->points = points;
    t->def.points = points;
    t->size = size;
    memcpy(t->target_pos, def->position, sizeof t->target_pos);
    memcpy(t->target_rot, def->rotation, sizeof t->target_rot);
    fbf__tool_pose_at(t, def->position, def->rotation, 1.0);
    t->used = 1;
}

static void distance_at(const fbf__tool *t, const double x[3], double margin, double *phi,
                        double n[3])
{
    fbf_status st = fbf__tool_distance(t, x, margin, phi, n);
    ck_assert_msg(st == FBF_OK, "distance at (%g %g %g): %s", x[0], x[1], x[2],
                  fbf_status_string(st));
}

/* Expects phi and n at the body point (x, y, z) to 1e-12. */
static void expect(const fbf__tool *t, double x, double y, double z, double phi, double nx,
                   double ny, double nz)
{
    const double p[3] = {x, y, z};
    double f, n[3];
    distance_at(t, p, 0.0, &f, n);
    ck_assert_msg(fabs(f - phi) <= 1e-12 && fabs(n[0] - nx) <= 1e-12 &&
                  fabs(n[1] - ny) <= 1e-12 && fabs(n[2] - nz) <= 1e-12,
                  "shape %d at (%g %g %g): phi %.17g n (%g %g %g), want %.17g (%g %g %g)",
                  (int)t->def.shape, x, y, z, f, n[0], n[1], n[2], phi, nx, ny, nz);
}

/* The box's signed distance in its frame (test's own closed form); *face: the nearest feature is
 * a face, clear of edges by 1e-3. */
static double box_reference(const double h[3], const double q[3], double nl[3], int *face)
{
    double e[3], out = 0.0, best = -HUGE_VAL, next = -HUGE_VAL;
    int d, outside = 0, axis = 0;
    for (d = 0; d < 3; d++) {
        e[d] = fabs(q[d]) - h[d];
        if (e[d] > 0.0) out += e[d] * e[d], outside++;
    }
    for (d = 0; d < 3; d++) {
        if (e[d] > best) next = best, best = e[d], axis = d;
        else if (e[d] > next) next = e[d];
    }
    for (d = 0; d < 3; d++) nl[d] = d == axis ? (q[d] < 0.0 ? -1.0 : 1.0) : 0.0;
    *face = outside <= 1 && best - next > 1e-3;
    if (outside == 0) return best;
    if (outside == 1) return best;
    for (d = 0; d < 3; d++) nl[d] = e[d] > 0.0 ? (q[d] < 0.0 ? -e[d] : e[d]) / sqrt(out) : 0.0;
    return sqrt(out);
}

/* The box h = (2, 2, 0.5) rotated 30 degrees about (1, 1, 1) / sqrt 3 and moved, as a BOX or as
 * the HULL of its 8 corners, against box_reference at 300 random points (within 0.5 of the box
 * or inside): distances always, normals where the nearest feature is a face, to tol. Counts the
 * misses and fails with the worst one, so that a message says how often and by how much. */
static void box_case(int hull, double margin, double tol)
{
    const double h[3] = {2.0, 2.0, 0.5}, c30 = cos(PI / 12.0), s30 = sin(PI / 12.0);
    double corners[24], worst = 0.0, worst_q[3] = {0, 0, 0}, worst_ref = 0.0, worst_got = 0.0;
    double worst_n = 0.0;
    fbf_tool_def td = fbf_default_tool_def();
    fbf__tool t;
    unsigned long long seed = 0x2545F4914F6CDD1DULL;
    int k, d, faces = 0, inside = 0, points = 0, missed = 0, missed_n = 0;
    for (k = 0; k < 8; k++)
        for (d = 0; d < 3; d++) corners[3 * k + d] = (k >> d & 1) ? h[d] : -h[d];
    td.shape = hull ? FBF_TOOL_HULL : FBF_TOOL_BOX;
    memcpy(td.half_extents, h, sizeof h);
    if (hull) td.points = corners, td.point_count = 8;
    td.position[0] = 0.3, td.position[1] = -0.2, td.position[2] = 0.1;
    td.rotation[0] = td.rotation[1] = td.rotation[2] = s30 / sqrt(3.0), td.rotation[3] = c30;
    make_tool(&t, &td, hull ? corners : NULL, 4.0);
    for (k = 0; k < 300; k++) {
        double q[3], x[3], nl[3], nb[3], phi, n[3], ref, e, en = 0.0;
        int face;
        q[0] = 2.5 * test_uniform(&seed), q[1] = 2.5 * test_uniform(&seed);
        q[2] = 1.0 * test_uniform(&seed);
        ref = box_reference(h, q, nl, &face);
        if (ref > 0.5) continue;
        for (d = 0; d < 3; d++) {
            x[d] = t.pos[d] + t.R[3 * d] * q[0] + t.R[3 * d + 1] * q[1] + t.R[3 * d + 2] * q[2];
            nb[d] = t.R[3 * d] * nl[0] + t.R[3 * d + 1] * nl[1] + t.R[3 * d + 2] * nl[2];
        }
        distance_at(&t, x, margin, &phi, n);
        e = fabs(phi - ref);
        if (face)
            for (d = 0; d < 3; d++) en = fmax(en, fabs(n[d] - nb[d]));
        missed += !(e <= tol), missed_n += !(en <= tol);
        if (!(e <= worst)) {
            worst = e, worst_ref = ref, worst_got = phi;
            memcpy(worst_q, q, sizeof q);
        }
        worst_n = fmax(worst_n, en);
        points++, faces += face, inside += ref < 0.0;
    }
    ck_assert_int_gt(faces, 50);
    ck_assert_int_gt(inside, 20);
    ck_assert_msg(missed == 0 && missed_n == 0,
                  "%s (margin %g): %d of %d distances and %d of %d face normals off by more "
                  "than %g; worst distance at q (%g %g %g): %.10g, want %.10g; worst normal "
                  "error %.3g", hull ? "hull" : "box", margin, missed, points, missed_n, faces,
                  tol, worst_q[0], worst_q[1], worst_q[2], worst_got, worst_ref, worst_n);
}

/* Pins the BOX closed form, posed, against the test's own box distance: distance and face
 * normal to 1e-12 at random points inside and within 0.5 outside. */
START_TEST(shapes_box_closed_form)
{
    box_case(0, 0.0, 1e-12);
}
END_TEST

/* Pins the HULL of the box's corners (libccd GJK + EPA, with the fallback) against the same
 * closed form, with a margin (0.6) that covers the points: distances always, normals where the
 * nearest feature is a face, to 1e-6. */
START_TEST(shapes_hull_matches_box)
{
    box_case(1, 0.6, 1e-6);
}
END_TEST

/* Pins the HULL at points exactly on its faces (where a contact solve leaves its active
 * vertices): status OK, phi = 0 to 1e-12 and the face's normal, for the unrotated box hull. */
START_TEST(shapes_hull_on_its_faces)
{
    static const double on[6][6] = { /* the point, then the face's outward normal */
        {0.0, 0.0, 0.5, 0.0, 0.0, 1.0},   {0.3, -1.0, -0.5, 0.0, 0.0, -1.0},
        {2.0, 0.1, 0.2, 1.0, 0.0, 0.0},   {-1.5, -2.0, 0.0, 0.0, -1.0, 0.0},
        {0.0, 0.0, -0.5, 0.0, 0.0, -1.0}, {-2.0, 0.0, 0.0, -1.0, 0.0, 0.0}};
    double corners[24];
    fbf_tool_def td = fbf_default_tool_def();
    fbf__tool t;
    int k, d;
    for (k = 0; k < 8; k++)
        for (d = 0; d < 3; d++) corners[3 * k + d] = (k >> d & 1) ? (d < 2 ? 2.0 : 0.5)
                                                                  : (d < 2 ? -2.0 : -0.5);
    td.shape = FBF_TOOL_HULL, td.points = corners, td.point_count = 8;
    make_tool(&t, &td, corners, 4.0);
    for (k = 0; k < 6; k++) {
        double phi = NAN, n[3] = {NAN, NAN, NAN};
        fbf_status st = fbf__tool_distance(&t, on[k], 0.0, &phi, n);
        ck_assert_msg(st == FBF_OK && fabs(phi) <= 1e-12 && fabs(n[0] - on[k][3]) <= 1e-9 &&
                      fabs(n[1] - on[k][4]) <= 1e-9 && fabs(n[2] - on[k][5]) <= 1e-9,
                      "hull at (%g %g %g) on a face: %s, phi %g, n (%g %g %g)", on[k][0],
                      on[k][1], on[k][2], fbf_status_string(st), phi, n[0], n[1], n[2]);
    }
}
END_TEST

/* Pins the SPHERE (phi = |x - c| - r, bit for bit), the CAPSULE (upright and along x), the
 * CYLINDER (side, cap, rim, inside) and a PLANE tilted 30 degrees about x, at points computed by
 * hand. */
START_TEST(shapes_against_closed_forms)
{
    fbf_tool_def d = fbf_default_tool_def();
    fbf__tool t;
    unsigned long long seed = 7;
    const double r2 = sqrt(0.5), s74 = sqrt(0.74), h3 = sqrt(3.0) / 2.0;
    int k;
    /* sphere of radius 0.7 at (0.1, -0.4, 2) */
    d.shape = FBF_TOOL_SPHERE, d.radius = 0.7;
    d.position[0] = 0.1, d.position[1] = -0.4, d.position[2] = 2.0;
    make_tool(&t, &d, NULL, 1.4);
    for (k = 0; k < 100; k++) {
        double x[3], v[3], phi, n[3], r;
        int j;
        for (j = 0; j < 3; j++) x[j] = d.position[j] + 1.5 * test_uniform(&seed);
        for (j = 0; j < 3; j++) v[j] = x[j] - d.position[j];
        r = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        distance_at(&t, x, 0.0, &phi, n);
        ck_assert_msg(phi == r - 0.7, "sphere: phi %.17g, want %.17g", phi, r - 0.7);
        for (j = 0; j < 3; j++) ck_assert_double_eq_tol(n[j], v[j] / r, 1e-15);
    }
    /* capsule: radius 0.5, half length 1, upright at (1, 2, 3) */
    memset(d.position, 0, sizeof d.position);
    d.shape = FBF_TOOL_CAPSULE, d.radius = 0.5, d.half_length = 1.0;
    d.position[0] = 1.0, d.position[1] = 2.0, d.position[2] = 3.0;
    make_tool(&t, &d, NULL, 2.0);
    expect(&t, 1.8, 2.0, 3.3, 0.3, 1.0, 0.0, 0.0);      /* side */
    expect(&t, 1.0, 2.6, 4.8, 0.5, 0.0, 0.6, 0.8);      /* beyond the upper end */
    expect(&t, 1.0, 2.0, 1.6, -0.1, 0.0, 0.0, -1.0);    /* inside the lower end */
    expect(&t, 1.2, 2.0, 3.0, -0.3, 1.0, 0.0, 0.0);     /* inside, by the side */
    /* the same along x: 90 degrees about y takes the tool's z to x */
    d.rotation[0] = 0.0, d.rotation[1] = r2, d.rotation[2] = 0.0, d.rotation[3] = r2;
    make_tool(&t, &d, NULL, 2.0);
    expect(&t, 2.5, 2.0, 3.7, s74 - 0.5, 0.5 / s74, 0.0, 0.7 / s74);
    expect(&t, 1.3, 2.0, 2.4, 0.1, 0.0, 0.0, -1.0);
    /* cylinder: radius 1, half length 0.5, at the origin */
    memset(d.position, 0, sizeof d.position);
    memcpy(d.rotation, identity_rot, sizeof d.rotation);
    d.shape = FBF_TOOL_CYLINDER, d.radius = 1.0, d.half_length = 0.5;
    make_tool(&t, &d, NULL, 2.0);
    expect(&t, 2.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0);      /* side */
    expect(&t, 0.0, 0.0, 0.9, 0.4, 0.0, 0.0, 1.0);      /* cap */
    expect(&t, 0.0, 1.3, -0.9, 0.5, 0.0, 0.6, -0.8);    /* beyond the rim */
    expect(&t, 0.5, 0.0, 0.1, -0.4, 0.0, 0.0, 1.0);     /* inside, the cap nearer */
    expect(&t, -0.9, 0.0, -0.2, -0.1, -1.0, 0.0, 0.0);  /* inside, the side nearer */
    /* plane at (0, 0, 1) tilted 30 degrees about x: normal (0, -1/2, sqrt3/2) */
    d.shape = FBF_TOOL_PLANE;
    d.position[2] = 1.0;
    d.rotation[0] = sin(PI / 12.0), d.rotation[1] = 0.0, d.rotation[2] = 0.0;
    d.rotation[3] = cos(PI / 12.0);
    make_tool(&t, &d, NULL, 1.0);
    expect(&t, 0.0, 0.0, 2.0, h3, 0.0, -0.5, h3);
    expect(&t, 3.0, 1.0, 1.0, -0.5, 0.0, -0.5, h3);
    expect(&t, 0.0, -2.0, 1.0, 1.0, 0.0, -0.5, h3);
    expect(&t, 1.0, 0.5, 1.0 + h3, 0.5, 0.0, -0.5, h3);
}
END_TEST

/* A support function's box: half extents h (tool frame). */
static void box_support(const double dir[3], double out[3], void *user)
{
    const double *h = user;
    int k;
    for (k = 0; k < 3; k++) out[k] = dir[k] < 0.0 ? -h[k] : h[k];
}

/* One step of an icosphere of radius r (top vertex fixed) against a box of half extent hr * r at
 * pose (p * r, q): by the closed-form BOX or by a support function (libccd), the tool's force. */
static fbf_tool_contact box_push(int support, int subdivisions, double r, double hr,
                                 const double p[3], const double q[4])
{
    fbf_mesh m;
    fbf_body_def def = fbf_default_body_def();
    fbf_tool_def td = fbf_default_tool_def();
    fbf_tool_contact c;
    fbf_body *b;
    double h[3];
    int id, i, top = 0, k;
    ck_assert_int_eq(fbf_mesh_icosphere(subdivisions, r, NULL, &m), FBF_OK);
    def.vertex_count = m.vertex_count, def.positions = m.positions;
    def.triangle_count = m.triangle_count, def.triangles = m.triangles;
    b = create(&def);
    for (i = 0; i < m.vertex_count; i++)
        if (m.positions[3 * i + 2] > m.positions[3 * top + 2]) top = i;
    ck_assert_int_eq(fbf_body_fix(b, top, FBF_AXIS_ALL), FBF_OK);
    for (k = 0; k < 3; k++) h[k] = hr * r, td.position[k] = p[k] * r;
    memcpy(td.rotation, q, sizeof td.rotation);
    if (support) {
        td.shape = FBF_TOOL_SUPPORT, td.support = box_support, td.support_user = h;
    } else {
        td.shape = FBF_TOOL_BOX;
        memcpy(td.half_extents, h, sizeof h);
    }
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
    step_ok(b, support ? "support box" : "box");
    c = contact_of(b, id);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return c;
}

/* A support function's box pushes as the closed-form BOX does, at sizes from 1.2e-4 to 1e4:
 * libccd's tolerances and CCD_EPS are absolute, so its queries run in a frame of the tool's
 * size. Both poses made libccd's EPA loop for ever (danfis/libccd#7) at r = 1.2e-4 before its
 * support calls were bounded, and its depths missed the contact (a vertex stayed inside). */
START_TEST(support_box_at_any_scale)
{
    static const double p742[3] = {0.0224879, 0.756859, 0.0}, id_rot[4] = {0, 0, 0, 1};
    static const double p738[3] = {0.0, 0.0, -0.927333};
    static const double q738[4] = {-0.675173, 0.078376, 0.663619, -0.312423};
    static const double scales[3] = {1.2e-4, 1.0, 1e4};
    int s, k;
    double q[4], qn = 0.0;
    for (k = 0; k < 4; k++) qn += q738[k] * q738[k];
    for (k = 0; k < 4; k++) q[k] = q738[k] / sqrt(qn);
    for (s = 0; s < 3; s++) {
        const double r = scales[s];
        const fbf_tool_contact a = box_push(0, 2, r, 0.308698, p742, id_rot);
        const fbf_tool_contact b = box_push(1, 2, r, 0.308698, p742, id_rot);
        const fbf_tool_contact c = box_push(0, 1, r, 0.468981, p738, q);
        const fbf_tool_contact d = box_push(1, 1, r, 0.468981, p738, q);
        ck_assert_int_gt(a.active_vertices, 0);
        ck_assert_int_gt(c.active_vertices, 0);
        ck_assert_int_eq(a.active_vertices, b.active_vertices);
        ck_assert_int_eq(c.active_vertices, d.active_vertices);
        for (k = 0; k < 3; k++) {
            ck_assert_msg(fabs(a.force[k] - b.force[k]) <= 1e-6 * norm3(a.force),
                          "r %g: support %g, box %g", r, b.force[k], a.force[k]);
            ck_assert_msg(fabs(c.force[k] - d.force[k]) <= 1e-6 * norm3(c.force),
                          "r %g rotated: support %g, box %g", r, d.force[k], c.force[k]);
        }
    }
}
END_TEST

/* A support function's sphere of radius *user (tool frame). */
static void sphere_support(const double dir[3], double out[3], void *user)
{
    const double r = *(const double *)user, len = norm3(dir);
    int k;
    for (k = 0; k < 3; k++) out[k] = r * dir[k] / len;
}

/* The sphere (equator fixed) pressed at its top by a ball of radius 0.5 lowered from z = 1.51 to
 * z1 over two increments, closed form or support function: the tool's force. */
static double ball_press(int support, double z1)
{
    static double radius = 0.5;
    const double target[3] = {0.0, 0.0, z1}, identity[4] = {0.0, 0.0, 0.0, 1.0};
    fbf_mesh m;
    fbf_body_def def;
    fbf_tool_def td = fbf_default_tool_def();
    fbf_body *b;
    double f;
    int id, i;
    sphere_mesh(&m);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    b = create(&def);
    for (i = 0; i < m.vertex_count; i++)
        if (fabs(m.positions[3 * i + 2]) < 0.05)
            ck_assert_int_eq(fbf_body_fix(b, i, FBF_AXIS_ALL), FBF_OK);
    if (support) {
        td.shape = FBF_TOOL_SUPPORT, td.support = sphere_support, td.support_user = &radius;
    } else {
        td.shape = FBF_TOOL_SPHERE, td.radius = radius;
    }
    td.position[2] = 1.51;
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_set_tool_pose(b, id, target, identity), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
    f = contact_of(b, id).force[2];
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return f;
}

/* A smooth support function (a ball) pushes as the closed-form SPHERE does, to 1e-6: EPA stopped
 * 1e-5 of the size short on it, and the pushed vertex, left at a depth EPA could not resolve nor
 * a step of 1e-6 leave, failed the step with FBF_E_NOT_FINITE (found through the Python tests). */
START_TEST(support_ball_presses_as_the_closed_form)
{
    static const double depths[2] = {1.46, 1.3};
    int k;
    for (k = 0; k < 2; k++) {
        const double closed = ball_press(0, depths[k]), smooth = ball_press(1, depths[k]);
        ck_assert_double_gt(closed, 0.0);
        ck_assert_msg(fabs(smooth - closed) <= 1e-6 * closed, "ball at %g: support %.12g, "
                      "closed form %.12g", depths[k], smooth, closed);
    }
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Bad input.
 */

static void nan_support(const double dir[3], double out[3], void *user)
{
    (void)dir, (void)user;
    out[0] = out[1] = out[2] = NAN;
}

#define EXPECT_REFUSED(call, status)                                                          \
    do {                                                                                      \
        fbf_status st_ = (call);                                                              \
        ck_assert_msg(st_ == (status), "%s: %s, want %s", #call, fbf_status_string(st_),     \
                      fbf_status_string(status));                                             \
        ck_assert_msg(fbf_body_state_hash(b) == hash, "%s changed the body", #call);          \
    } while (0)

/* Pins that bad tools, poses, ids and NULLs are refused with the documented status (and a
 * message) and change nothing, and that a support function returning NaN fails the step with
 * FBF_E_NOT_FINITE, leaving the body as it was. */
START_TEST(bad_input)
{
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *b;
    fbf_tool_def td;
    fbf_tool_contact c;
    double flat[18], f[3 * 162], x0[3 * 162], x1[3 * 162];
    const double pos[3] = {0.0, 0.0, -1.5}, bad_pos[3] = {0.0, NAN, 0.0};
    const double bad_rot[4] = {0.0, 0.0, 0.0, 1.0 + 1e-5};
    const int ids[3] = {-1, 99, 0};
    uint64_t hash;
    int id = -1, good = -1, removed = -1, k;
    sphere_mesh(&m);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    def.density = 0.0;
    b = create(&def);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8 - 1e-9), FBF_OK);
    hash = fbf_body_state_hash(b);

    for (k = 0; k < 6; k++) /* six points of a hexagon in the plane z = 0.2 */
        flat[3 * k] = cos(k * PI / 3.0), flat[3 * k + 1] = sin(k * PI / 3.0),
        flat[3 * k + 2] = 0.2;
    td = fbf_default_tool_def();
    td.shape = FBF_TOOL_HULL, td.points = flat, td.point_count = 6;
    EXPECT_REFUSED(fbf_body_add_tool(b, &td, &id), FBF_E_INVALID_ARGUMENT);
    ck_assert_msg(strlen(fbf_body_last_error(b)) > 0, "no message for a flat hull");
    td = fbf_default_tool_def();
    memcpy(td.rotation, bad_rot, sizeof td.rotation);
    EXPECT_REFUSED(fbf_body_add_tool(b, &td, &id), FBF_E_INVALID_ARGUMENT);
    ck_assert(strlen(fbf_body_last_error(b)) > 0);
    td = fbf_default_tool_def();
    td.position[1] = NAN;
    EXPECT_REFUSED(fbf_body_add_tool(b, &td, &id), FBF_E_NOT_FINITE);
    td = fbf_default_tool_def();
    td.shape = FBF_TOOL_SPHERE, td.radius = 0.0;
    EXPECT_REFUSED(fbf_body_add_tool(b, &td, &id), FBF_E_INVALID_ARGUMENT);
    td = fbf_default_tool_def();
    td.shape = (fbf_tool_shape)99;
    EXPECT_REFUSED(fbf_body_add_tool(b, &td, &id), FBF_E_INVALID_ARGUMENT);
    td = fbf_default_tool_def();
    td.friction = (fbf_friction)7;
    EXPECT_REFUSED(fbf_body_add_tool(b, &td, &id), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(id, -1);
    td = fbf_default_tool_def();
    EXPECT_REFUSED(fbf_body_add_tool(NULL, &td, &id), FBF_E_INVALID_ARGUMENT);
    EXPECT_REFUSED(fbf_body_add_tool(b, NULL, &id), FBF_E_INVALID_ARGUMENT);
    EXPECT_REFUSED(fbf_body_add_tool(b, &td, NULL), FBF_E_INVALID_ARGUMENT);

    /* a valid tool (a sphere far below) and one added then removed */
    td = fbf_default_tool_def();
    td.shape = FBF_TOOL_SPHERE, td.radius = 0.1;
    memcpy(td.position, pos, sizeof pos);
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &good), FBF_OK);
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &removed), FBF_OK);
    ck_assert_int_ne(good, removed);
    ck_assert_int_eq(fbf_body_remove_tool(b, removed), FBF_OK);
    ck_assert(fbf_body_state_hash(b) == hash);
    for (k = 0; k < 3; k++) {
        const int bad = k == 2 ? removed : ids[k];
        EXPECT_REFUSED(fbf_body_set_tool_pose(b, bad, pos, identity_rot),
                       FBF_E_INVALID_ARGUMENT);
        EXPECT_REFUSED(fbf_body_remove_tool(b, bad), FBF_E_INVALID_ARGUMENT);
        EXPECT_REFUSED(fbf_body_get_tool_contact(b, bad, &c), FBF_E_INVALID_ARGUMENT);
    }
    EXPECT_REFUSED(fbf_body_set_tool_pose(b, good, bad_pos, identity_rot), FBF_E_NOT_FINITE);
    EXPECT_REFUSED(fbf_body_set_tool_pose(b, good, pos, bad_rot), FBF_E_INVALID_ARGUMENT);
    EXPECT_REFUSED(fbf_body_set_tool_pose(b, good, NULL, identity_rot), FBF_E_INVALID_ARGUMENT);
    EXPECT_REFUSED(fbf_body_set_tool_pose(b, good, pos, NULL), FBF_E_INVALID_ARGUMENT);
    EXPECT_REFUSED(fbf_body_set_tool_pose(NULL, good, pos, identity_rot),
                   FBF_E_INVALID_ARGUMENT);
    EXPECT_REFUSED(fbf_body_remove_tool(NULL, good), FBF_E_INVALID_ARGUMENT);
    EXPECT_REFUSED(fbf_body_get_tool_contact(b, good, NULL), FBF_E_INVALID_ARGUMENT);
    EXPECT_REFUSED(fbf_body_get_tool_contact(NULL, good, &c), FBF_E_INVALID_ARGUMENT);
    EXPECT_REFUSED(fbf_body_get_contact_forces(b, NULL), FBF_E_INVALID_ARGUMENT);
    EXPECT_REFUSED(fbf_body_get_contact_forces(NULL, f), FBF_E_INVALID_ARGUMENT);
    /* the valid tool still answers, with nothing touched */
    ck_assert_int_eq(fbf_body_get_tool_contact(b, good, &c), FBF_OK);
    ck_assert_int_eq(c.active_vertices, 0);

    /* a support function that returns NaN, around the bottom of the body */
    td = fbf_default_tool_def();
    td.shape = FBF_TOOL_SUPPORT, td.support = nan_support;
    td.position[2] = -1.0;
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(b, x0), FBF_OK);
    EXPECT_REFUSED(fbf_body_step(b, 1), FBF_E_NOT_FINITE);
    ck_assert(strlen(fbf_body_last_error(b)) > 0);
    ck_assert_int_eq(fbf_body_get_positions(b, x1), FBF_OK);
    ck_assert(memcmp(x0, x1, sizeof x0) == 0);
    ck_assert_int_eq(fbf_body_get_contact_forces(b, f), FBF_OK);
    ck_assert(max_abs(f, 3 * 162) == 0.0);
    /* without it the body steps again */
    ck_assert_int_eq(fbf_body_remove_tool(b, id), FBF_OK);
    step_ok(b, "after removing the NaN tool");
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * A moving probe.
 */

/* A SPHERE probe of radius r under the sphere (cap z >= 0.8 fixed, linear, exact volume) rising
 * from z = -1 - r - 0.3 in steps of 0.1 until it indents the bottom by `indent` (a multiple of
 * 0.1), then going back down as far: after every step no vertex inside the probe by more than
 * 1e-9 and, while it touches, a force on the probe along -z; at the deepest at least min_active
 * vertices touch; at the end no contact and the rest shape to 1e-9. */
static void probe_case(double r, double indent, int min_active)
{
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *b;
    fbf_tool_def td = fbf_default_tool_def();
    double x[3 * 162], u[3 * 162], V0;
    const double start = -1.0 - r - 0.3;
    const int rise = (int)floor((0.3 + indent) / 0.1 + 0.5);
    int id = -1, k, i, touched = 0;
    sphere_mesh(&m);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    def.density = 0.0;
    b = create(&def);
    V0 = fbf_body_rest_volume(b);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8 - 1e-9), FBF_OK);
    td.shape = FBF_TOOL_SPHERE, td.radius = r, td.position[2] = start;
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
    for (k = 1; k <= 2 * rise; k++) {
        const double z = start + 0.1 * (k <= rise ? k : 2 * rise - k);
        double closest = HUGE_VAL;
        fbf_tool_contact c;
        char what[80];
        snprintf(what, sizeof what, "probe r = %g at z = %g (step %d)", r, z, k);
        set_pose(b, id, 0.0, 0.0, z, identity_rot);
        step_ok(b, what);
        c = contact_of(b, id);
        ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
        for (i = 0; i < 162; i++) {
            const double v[3] = {x[3 * i], x[3 * i + 1], x[3 * i + 2] - z};
            closest = fmin(closest, norm3(v));
        }
        ck_assert_msg(closest >= r - 1e-9, "%s: a vertex %.3g inside the probe", what,
                      r - closest);
        ck_assert_msg(fabs(fbf_body_volume(b) / V0 - 1.0) <= 1e-12, "%s: V/V0 - 1 = %g", what,
                      fbf_body_volume(b) / V0 - 1.0);
        if (k == rise) {
            ck_assert_msg(c.active_vertices >= min_active, "%s: %d vertices touch, want >= %d",
                          what, c.active_vertices, min_active);
            ck_assert_msg(closest <= r + 1e-9, "%s: nothing touches the probe", what);
            ck_assert_msg(c.force[2] < 0.0, "%s: force z %g", what, c.force[2]);
        }
        if (c.active_vertices > 0) {
            touched++;
            ck_assert_msg(c.force[2] <= 0.0 && fabs(c.force[2]) >= norm3(c.force) * 0.99,
                          "%s: force on the probe (%g %g %g)", what, c.force[0], c.force[1],
                          c.force[2]);
        }
    }
    ck_assert_int_gt(touched, 0);
    ck_assert_int_eq(contact_of(b, id).active_vertices, 0);
    ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
    ck_assert_msg(max_abs(u, 3 * 162) <= 1e-9, "probe r = %g: |u| = %g after it left", r,
                  max_abs(u, 3 * 162));
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}

/* Pins the small probe of the brief (radius 0.2, from z = -1.5 to -1.1 and back: it indents the
 * bottom by 0.1 and touches the lowest vertex alone) and a wide one (radius 1, indenting by
 * 0.3) that holds the lowest vertex and its ring (7 vertices measured), so that the curved
 * contact's relinearisation is exercised: no vertex inside, the exact volume, the body pushing
 * the probe down, release. */
START_TEST(moving_sphere_probe)
{
    probe_case(0.2, 0.1, 1);
    probe_case(1.0, 0.3, 4);
}
END_TEST

/* Pins a capsule instrument lying along x (rotated 90 degrees about y), radius 0.3, pressed up
 * into the bottom of the hung sphere by 0.2 and withdrawn: no vertex within the capsule by more
 * than 1e-9 (distance to its axis segment >= radius), several vertices pushed, the force on the
 * instrument down, the volume exact; after it leaves, no contact and (linear) back to rest. */
START_TEST(capsule_instrument)
{
    static const double about_y[4] = {0.0, 0.70710678118654752, 0.0, 0.70710678118654752};
    const double r = 0.3, half = 0.5, start = -1.0 - 0.3 - 0.1;
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *b;
    fbf_tool_def td = fbf_default_tool_def();
    double x[3 * 162], u[3 * 162];
    int id = -1, k, i, most = 0;
    sphere_mesh(&m);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    def.density = 0.0;
    b = create(&def);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8 - 1e-9), FBF_OK);
    td.shape = FBF_TOOL_CAPSULE, td.radius = r, td.half_length = half, td.position[2] = start;
    memcpy(td.rotation, about_y, sizeof about_y);
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
    for (k = 1; k <= 12; k++) {
        const double z = start + 0.05 * (k <= 6 ? k : 12 - k);
        fbf_tool_contact c;
        set_pose(b, id, 0.0, 0.0, z, about_y);
        step_ok(b, "capsule");
        c = contact_of(b, id);
        most = c.active_vertices > most ? c.active_vertices : most;
        ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
        for (i = 0; i < 162; i++) { /* distance to the segment |x| <= half on the line y = 0, z */
            const double cx = fmax(-half, fmin(half, x[3 * i]));
            const double v[3] = {x[3 * i] - cx, x[3 * i + 1], x[3 * i + 2] - z};
            ck_assert_msg(norm3(v) >= r - 1e-9, "step %d: vertex %d %.3g inside the capsule", k,
                          i, r - norm3(v));
        }
        ck_assert_double_le(fabs(fbf_body_volume(b) / fbf_body_rest_volume(b) - 1.0), 1e-12);
        if (c.active_vertices > 0) /* pushes down; a vertex just touching pushes ~0 */
            ck_assert_msg(c.force[2] < 1e-12, "step %d: force z %g", k, c.force[2]);
    }
    ck_assert_int_ge(most, 3);
    ck_assert_int_eq(contact_of(b, id).active_vertices, 0);
    ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
    ck_assert_double_le(max_abs(u, 3 * 162), 1e-9);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Pins the documented answer when a tool reaches fixed vertices: a plate pressed down onto the
 * sphere's fixed cap (z >= 0.8) to z = 0.85: the fixed vertices stay where their fixes hold them
 * (inside the plate), are not counted, carry no contact force; the step succeeds. */
START_TEST(tool_on_fixed_vertices)
{
    static const double flip[4] = {1.0, 0.0, 0.0, 0.0};
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *b;
    fbf_tool_def td = fbf_default_tool_def();
    double u[3 * 162], f[3 * 162];
    fbf_step_stats s;
    int id = -1, i, inside = 0;
    sphere_mesh(&m);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    def.density = 0.0;
    b = create(&def);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8 - 1e-9), FBF_OK);
    td.position[2] = 1.001;
    memcpy(td.rotation, flip, sizeof flip); /* solid z >= h */
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
    set_pose(b, id, 0.0, 0.0, 0.85, flip);
    step_ok(b, "plate on the cap");
    ck_assert_int_eq(contact_of(b, id).active_vertices, 0);
    ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
    ck_assert_int_eq(fbf_body_get_contact_forces(b, f), FBF_OK);
    for (i = 0; i < 162; i++) {
        if (m.positions[3 * i + 2] < 0.8 - 1e-9) continue;
        ck_assert(u[3 * i] == 0.0 && u[3 * i + 1] == 0.0 && u[3 * i + 2] == 0.0);
        ck_assert(f[3 * i] == 0.0 && f[3 * i + 1] == 0.0 && f[3 * i + 2] == 0.0);
        inside += m.positions[3 * i + 2] > 0.85 + 1e-9;
    }
    /* (c, issue 21) fixed in all axes, they stay inside, held by their supports: reported */
    ck_assert_int_gt(inside, 1);
    ck_assert_int_eq(fbf_body_get_stats(b, &s), FBF_OK);
    ck_assert_int_eq(s.tool_blocked_vertices, inside);
    ck_assert_double_eq_tol(s.tool_blocked_depth, 0.15, 1e-12); /* the pole, z = 1 */
    set_pose(b, id, 0.0, 0.0, 1.001, flip);
    step_ok(b, "plate off the cap");
    ck_assert_int_eq(fbf_body_get_stats(b, &s), FBF_OK);
    ck_assert_int_eq(s.tool_blocked_vertices, 0);
    ck_assert_double_le(max_abs(u, 3 * 162), 1.0); /* a body still */
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Bodies held by tools alone (issue 12, item 4): an axis with no fixed vertex.
 */

/* sum_i rho a h_i S_i,z on the current shape of b (h_i = z_top - z_i): the z load of gravity a
 * (pointing down) applied in one Euler increment with the paper's volume row. */
static double hydrostatic_z(const fbf_body *b, double rho, double a)
{
    const int N = fbf_body_vertex_count(b);
    double x[3 * 162], S[3 * 162], top = -HUGE_VAL, sum = 0.0;
    int i;
    ck_assert_int_le(N, 162);
    ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
    ck_assert_int_eq(fbf_body_get_vertex_areas(b, S), FBF_OK);
    for (i = 0; i < N; i++) top = fmax(top, x[3 * i + 2]);
    for (i = 0; i < N; i++) sum += rho * a * (top - x[3 * i + 2]) * S[3 * i + 2];
    return sum;
}

static void gravity(fbf_body *b, double gz)
{
    const double a[3] = {0.0, 0.0, gz};
    ck_assert_int_eq(fbf_body_set_acceleration(b, a), FBF_OK);
}

/* The lowest z of the body's vertices. */
static double lowest_z(const fbf_body *b)
{
    double x[3 * 162], low = HUGE_VAL;
    int i;
    ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
    for (i = 0; i < fbf_body_vertex_count(b); i++) low = fmin(low, x[3 * i + 2]);
    return low;
}

/* The sum over the vertices of 3N forces, per axis. */
static void sum_forces(const double *f, int N, double out[3])
{
    int i, d;
    for (d = 0; d < 3; d++) out[d] = 0.0;
    for (i = 0; i < N; i++)
        for (d = 0; d < 3; d++) out[d] += f[3 * i + d];
}

/* ---------------------------------------------------------------------------------------------
 * Tools on partly fixed vertices (issue 21, item 4): a vertex fixed in some axes is pushed along
 * its free ones; one the tool cannot push is held by its support and reported.
 */

enum { POLE = 25, SOUTH = 28 }; /* icosphere(2)'s (0, 0, 1) and (0, 0, -1) */

static fbf_step_stats stats_now(const fbf_body *b)
{
    fbf_step_stats s;
    ck_assert_int_eq(fbf_body_get_stats(b, &s), FBF_OK);
    return s;
}

/* The 162 sphere (Y = gamma = 3, no gravity) held by its lower cap (z <= -0.8, all axes), the
 * pole (0, 0, 1) fixed in `axes`, and a plane solid above 1.001 turned by `tilt` radians about x
 * (friction as given), lowered to z = h at the axis in `steps` steps. */
/* The solver and boundary condition of pole_under_plate's bodies (a test may set them). */
static fbf_solver pole_solver = FBF_SOLVER_AUTO;
static fbf_bc pole_bc = FBF_BC_ELIMINATE;

static fbf_body *pole_under_plate(const fbf_mesh *m, fbf_mode mode, unsigned axes, double tilt,
                                  fbf_friction friction, double h, int steps, int *plate)
{
    /* the plane's frame turned 180 degrees about x (solid z >= 0), then by tilt about x */
    const double rot[4] = {cos(0.5 * tilt), 0.0, 0.0, -sin(0.5 * tilt)};
    fbf_body_def def = test_sphere_def(m, mode);
    fbf_tool_def td = fbf_default_tool_def();
    fbf_body *b;
    int i, k;
    ck_assert(m->positions[3 * POLE + 2] == 1.0 && m->positions[3 * SOUTH + 2] == -1.0);
    def.density = 0.0;
    def.solver = pole_solver;
    def.bc = pole_bc;
    b = create(&def);
    for (i = 0; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] <= -0.8)
            ck_assert_int_eq(fbf_body_fix(b, i, FBF_AXIS_ALL), FBF_OK);
    if (axes) ck_assert_int_eq(fbf_body_fix(b, POLE, axes), FBF_OK);
    td.position[2] = 1.001;
    memcpy(td.rotation, rot, sizeof rot);
    td.friction = friction;
    ck_assert_int_eq(fbf_body_add_tool(b, &td, plate), FBF_OK);
    for (k = 1; k <= steps; k++) {
        set_pose(b, *plate, 0.0, 0.0, 1.001 + (h - 1.001) * k / steps, rot);
        step_ok(b, "plate on the pole");
    }
    return b;
}

/* The plate's signed distance of x (> 0 outside), for the plate of pole_under_plate at h. */
static double plate_gap(double tilt, double h, const double x[3])
{
    /* outward normal (0, sin tilt, -cos tilt) through (0, 0, h): the frame's z turned by
     * 180 degrees + tilt about x */
    return sin(tilt) * x[1] - cos(tilt) * (x[2] - h);
}

/* Sum of the reactions and of the contact forces balance (no other load): |sum| <= 1e-9 of the
 * plate's force, and the plate's force is minus the contact forces' sum. */
static void check_balance(const fbf_body *b, int plate, const char *what)
{
    double r[3 * 162], f[3 * 162], sr[3], sf[3];
    const fbf_tool_contact c = contact_of(b, plate);
    const double scale = norm3(c.force);
    int d;
    ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
    ck_assert_int_eq(fbf_body_get_contact_forces(b, f), FBF_OK);
    sum_forces(r, 162, sr);
    sum_forces(f, 162, sf);
    ck_assert_msg(scale > 1e-3, "%s: plate force %g", what, scale);
    for (d = 0; d < 3; d++) {
        ck_assert_msg(fabs(sr[d] - sf[d]) <= 1e-9 * scale, "%s: %c: reactions %.17g, contact "
                      "%.17g (plate %g)", what, "xyz"[d], sr[d], sf[d], scale);
        ck_assert_msg(fabs(c.force[d] + sf[d]) <= 1e-12 * scale, "%s: %c: plate %.17g, contact "
                      "%.17g", what, "xyz"[d], c.force[d], sf[d]);
    }
}

/* (a) The pole fixed in x and y (a symmetry support) under a plate lowered from 1.001 to 0.9:
 * it moves with the plate (before issue 21 it stayed at z = 1, 0.1 inside), no vertex is inside,
 * x and y stay exactly where they were, and the reactions balance the contact forces. Tilted by
 * 10 degrees, the push's part along y goes to the pole's support: the balance holds only if the
 * reactions take it (the pole's contact force has a y part, and the pole moves along z only). */
START_TEST(partly_fixed_pole_moves_with_the_plate)
{
    fbf_mesh m = {0};
    int mode, tilted;
    sphere_mesh(&m);
    for (mode = 0; mode < 2; mode++)
        for (tilted = 0; tilted < 2; tilted++) {
            const double tilt = tilted ? 10.0 * PI / 180.0 : 0.0;
            char what[64];
            double x[3 * 162], f[3 * 162];
            int plate, i;
            fbf_body *b = pole_under_plate(&m, mode ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR,
                                           FBF_AXIS_X | FBF_AXIS_Y, tilt, FBF_FRICTION_NONE,
                                           0.9, 4, &plate);
            snprintf(what, sizeof what, "mode %d, tilt %g", mode, tilt);
            ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
            ck_assert_int_eq(fbf_body_get_contact_forces(b, f), FBF_OK);
            for (i = 0; i < 162; i++)
                ck_assert_msg(plate_gap(tilt, 0.9, x + 3 * i) >= -1e-9, "%s: vertex %d %.3g "
                              "inside", what, i, -plate_gap(tilt, 0.9, x + 3 * i));
            ck_assert_msg(fabs(plate_gap(tilt, 0.9, x + 3 * POLE)) <= 1e-9, "%s: pole %.17g off "
                          "the plate", what, plate_gap(tilt, 0.9, x + 3 * POLE));
            ck_assert_msg(x[3 * POLE] == 0.0 && x[3 * POLE + 1] == 0.0, "%s: pole at (%g, %g)",
                          what, x[3 * POLE], x[3 * POLE + 1]);
            ck_assert_msg(f[3 * POLE + 2] < 0.0, "%s: pole force z %g", what, f[3 * POLE + 2]);
            ck_assert_msg(tilted ? f[3 * POLE + 1] > 0.1 * fabs(f[3 * POLE + 2])
                                 : f[3 * POLE + 1] == 0.0,
                          "%s: pole force y %g", what, f[3 * POLE + 1]);
            ck_assert_int_eq(stats_now(b).tool_blocked_vertices, 0);
            ck_assert(stats_now(b).tool_blocked_depth == 0.0);
            check_balance(b, plate, what);
            fbf_body_destroy(b);
        }
    fbf_mesh_free(&m);
}
END_TEST

/* (a) through every solver and both boundary conditions, the plate tilted by 10 degrees: no
 * vertex inside, the pole on the plate, the reactions balancing the contact forces (under the
 * penalty the pole's fixed axes give by about 1e-10, the paper's 1/fixed_stiffness). */
START_TEST(partly_fixed_pole_every_solver)
{
    const double tilt = 10.0 * PI / 180.0;
    fbf_mesh m = {0};
    int k, bc;
    sphere_mesh(&m);
    for (k = 0; k < 4; k++)
        for (bc = 0; bc < 2; bc++) {
            char what[64];
            double x[3 * 162];
            int plate, i;
            fbf_body *b;
            if (!test_solver_or_skip(all_solvers[k])) continue;
            pole_solver = all_solvers[k];
            pole_bc = bc ? FBF_BC_PENALTY : FBF_BC_ELIMINATE;
            b = pole_under_plate(&m, FBF_MODE_LINEAR, FBF_AXIS_X | FBF_AXIS_Y, tilt,
                                 FBF_FRICTION_NONE, 0.9, 4, &plate);
            snprintf(what, sizeof what, "%s, bc %d", fbf_solver_name(all_solvers[k]), bc);
            ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
            for (i = 0; i < 162; i++)
                ck_assert_msg(plate_gap(tilt, 0.9, x + 3 * i) >= -1e-9, "%s: vertex %d inside",
                              what, i);
            ck_assert_msg(fabs(plate_gap(tilt, 0.9, x + 3 * POLE)) <= 1e-9, "%s: pole off", what);
            ck_assert_double_le(fabs(x[3 * POLE]) + fabs(x[3 * POLE + 1]), 1e-9);
            check_balance(b, plate, what);
            fbf_body_destroy(b);
        }
    pole_solver = FBF_SOLVER_AUTO;
    pole_bc = FBF_BC_ELIMINATE;
    fbf_mesh_free(&m);
}
END_TEST

/* (b) The pole fixed in z only under a plate normal to z: its free axes cannot take it out, so
 * it stays at z = 1 (exactly), 0.1 inside the plate, with no contact force; the stats report
 * it with its depth, its neighbours are on the plate, and its reaction takes the push they pass
 * on (down, -z) so that the reactions balance the plate. Raising the plate clears the report. */
START_TEST(pole_fixed_in_z_is_held_by_its_support)
{
    fbf_mesh m = {0};
    double x[3 * 162], f[3 * 162], r[3 * 162];
    fbf_step_stats s;
    int plate, i, mode;
    sphere_mesh(&m);
    for (mode = 0; mode < 2; mode++) {
        fbf_body *b = pole_under_plate(&m, mode ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR,
                                       FBF_AXIS_Z, 0.0, FBF_FRICTION_NONE, 0.9, 4, &plate);
        const double fz = contact_of(b, plate).force[2];
        ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
        ck_assert_int_eq(fbf_body_get_contact_forces(b, f), FBF_OK);
        ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
        ck_assert(x[3 * POLE + 2] == 1.0);
        ck_assert(f[3 * POLE] == 0.0 && f[3 * POLE + 1] == 0.0 && f[3 * POLE + 2] == 0.0);
        for (i = 0; i < 162; i++)
            if (i != POLE) ck_assert_double_le(x[3 * i + 2], 0.9 + 1e-9);
        s = stats_now(b);
        ck_assert_int_eq(s.tool_blocked_vertices, 1);
        ck_assert_double_eq_tol(s.tool_blocked_depth, 0.1, 1e-12);
        ck_assert_int_ge(contact_of(b, plate).active_vertices, 5);
        ck_assert_msg(r[3 * POLE + 2] < -0.01 * fz, "mode %d: pole reaction z %g, plate %g", mode,
                      r[3 * POLE + 2], fz);
        check_balance(b, plate, "fixed in z");
        set_pose(b, plate, 0.0, 0.0, 1.1, flip_x_rot);
        step_ok(b, "plate raised");
        s = stats_now(b);
        ck_assert_int_eq(s.tool_blocked_vertices, 0);
        ck_assert(s.tool_blocked_depth == 0.0);
        fbf_body_destroy(b);
    }
    fbf_mesh_free(&m);
}
END_TEST

/* (d) The pole fixed in x only, pressed along z: it moves as the free pole does (the free one
 * keeps x = 0 by symmetry, to rounding), its x exactly 0; frictionless and sticking (the x-fixed
 * pole's one free tangent, y, against the free pole's two), over two steps so that the second
 * holds the stuck vertices. */
START_TEST(pole_fixed_in_x_moves_as_a_free_one)
{
    fbf_mesh m = {0};
    int friction;
    sphere_mesh(&m);
    for (friction = 0; friction < 2; friction++) {
        const fbf_friction fr = friction ? FBF_FRICTION_STICK : FBF_FRICTION_NONE;
        double u[3 * 162], v[3 * 162], umax, diff = 0.0;
        int plate, i;
        fbf_body *b = pole_under_plate(&m, FBF_MODE_LINEAR, FBF_AXIS_X, 0.0, fr, 0.9, 2, &plate);
        fbf_body *c = pole_under_plate(&m, FBF_MODE_LINEAR, 0u, 0.0, fr, 0.9, 2, &plate);
        ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
        ck_assert_int_eq(fbf_body_get_displacements(c, v), FBF_OK);
        umax = max_abs(v, 3 * 162);
        for (i = 0; i < 3 * 162; i++) diff = fmax(diff, fabs(u[i] - v[i]));
        ck_assert(u[3 * POLE] == 0.0);
        ck_assert_double_le(fabs(v[3 * POLE]), 1e-14);
        ck_assert_double_eq_tol(u[3 * POLE + 2], -0.1, 1e-9);
        ck_assert_msg(diff <= 1e-12 * umax, "friction %d: fixed in x against free: %g of %g",
                      friction, diff, umax);
        ck_assert_int_eq(contact_of(b, plate).active_vertices,
                         contact_of(c, plate).active_vertices);
        fbf_body_destroy(b);
        fbf_body_destroy(c);
    }
    fbf_mesh_free(&m);
}
END_TEST

/* Pins a body free in z resting on a plate (the 162 icosphere, its top vertex held in x and y
 * only, a PLANE whose surface z = -1 touches its bottom): gravity 0 -> -10 in one Euler increment
 * with the paper's volume row gives a plate force (on the tool) equal to the summed hydrostatic
 * load sum rho 10 h_i S_i,z of the rest shape (negative, down) to 1e-9, nothing along x, y,
 * no vertex below the plate, no reaction at all in z (the pin carries nothing); then, with the
 * defaults (exact volume, midpoint, 10 increments), the exact volume, no penetration, several
 * vertices on the plate and a force within 1 % of the first (measured 0.37 %). */
START_TEST(resting_on_a_plate)
{
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *b;
    double r[3 * 162], f[3 * 162], fs[3], load = 0.0, ztop = -HUGE_VAL, V0;
    int top = -1, plate, i, pass;
    sphere_mesh(&m);
    for (i = 0; i < m.vertex_count; i++)
        if (m.positions[3 * i + 2] > ztop) ztop = m.positions[3 * i + 2], top = i;
    for (pass = 0; pass < 2; pass++) {
        const char *what = pass == 0 ? "euler, paper volume" : "defaults, 10 increments";
        fbf_tool_contact c;
        double fz;
        def = test_sphere_def(&m, FBF_MODE_LINEAR);
        def.density = 1.0;
        if (pass == 0) def.stepping = FBF_STEPPING_EULER, def.volume = FBF_VOLUME_PAPER;
        b = create(&def);
        V0 = fbf_body_rest_volume(b);
        ck_assert_int_eq(fbf_body_fix(b, top, FBF_AXIS_X | FBF_AXIS_Y), FBF_OK);
        plate = add_plane(b, -1.0, identity_rot);
        if (pass == 0) load = hydrostatic_z(b, 1.0, 10.0);
        ck_assert(load < 0.0);
        gravity(b, -10.0);
        ck_assert_msg(fbf_body_step(b, pass == 0 ? 1 : 10) == FBF_OK, "%s: step: %s", what,
                      fbf_body_last_error(b));
        c = contact_of(b, plate);
        fz = c.force[2];
        ck_assert_msg(lowest_z(b) >= -1.0 - 1e-9, "%s: a vertex at z = %.17g below the plate",
                      what, lowest_z(b));
        ck_assert_msg(fabs(c.force[0]) <= 1e-9 * fabs(fz) && fabs(c.force[1]) <= 1e-9 * fabs(fz),
                      "%s: plate force (%g %g %g) not along z", what, c.force[0], c.force[1],
                      fz);
        ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
        for (i = 0; i < 162; i++)
            ck_assert_msg(r[3 * i + 2] == 0.0, "%s: reaction z %g at vertex %d", what,
                          r[3 * i + 2], i);
        ck_assert_int_eq(fbf_body_get_contact_forces(b, f), FBF_OK);
        sum_forces(f, 162, fs);
        ck_assert_msg(fabs(fs[2] + fz) <= 1e-9 * fabs(fz), "%s: contact forces sum %.17g, plate "
                      "%.17g", what, fs[2], fz);
        if (pass == 0) {
            ck_assert_msg(fabs(fz - load) <= 1e-9 * fabs(load),
                          "%s: plate force z %.17g, hydrostatic load %.17g (rel %.3g)", what, fz,
                          load, fz / load - 1.0);
        } else {
            ck_assert_msg(fabs(fbf_body_volume(b) / V0 - 1.0) <= 1e-12, "%s: V/V0 - 1 = %g",
                          what, fbf_body_volume(b) / V0 - 1.0);
            ck_assert_msg(fabs(fz / load - 1.0) <= 0.01, "%s: plate force %.10g, Euler %.10g",
                          what, fz, load);
            ck_assert_msg(c.active_vertices > 1, "%s: %d vertices on the plate", what,
                          c.active_vertices);
        }
        fbf_body_destroy(b);
    }
    fbf_mesh_free(&m);
}
END_TEST

/* Pins the reactions without tools, in both modes: the sphere hung by its cap (z >= 0.8),
 * gravity -10 in one Euler increment with the paper's row: the reactions sum to the hydrostatic
 * load of the rest shape (1e-9); then a vertex more is fixed (linear mode folds what the old
 * fixed set took) and gravity goes to -12: they sum to both increments' loads, the second's on
 * the shape after the first. */
START_TEST(reactions_carry_the_load)
{
    int mode;
    for (mode = 0; mode < 2; mode++) {
        fbf_mesh m = {0};
        fbf_body_def def;
        fbf_body *b;
        double r[3 * 162], sum[3], load;
        int low = 0, i;
        sphere_mesh(&m);
        def = test_sphere_def(&m, mode ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR);
        def.stepping = FBF_STEPPING_EULER, def.volume = FBF_VOLUME_PAPER;
        b = create(&def);
        ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8 - 1e-9), FBF_OK);
        load = hydrostatic_z(b, 1.0, 10.0);
        gravity(b, -10.0);
        step_ok(b, "gravity 10");
        ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
        sum_forces(r, 162, sum);
        ck_assert_msg(fabs(sum[2] - load) <= 1e-9 * fabs(load), "mode %d: reactions %.17g, "
                      "load %.17g", mode, sum[2], load);
        for (i = 1; i < 162; i++)
            if (m.positions[3 * i + 2] < m.positions[3 * low + 2]) low = i;
        load += hydrostatic_z(b, 1.0, 2.0); /* the next increment's, on this shape */
        ck_assert_int_eq(fbf_body_fix(b, low, FBF_AXIS_X), FBF_OK);
        gravity(b, -12.0);
        step_ok(b, "gravity 12");
        ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
        sum_forces(r, 162, sum);
        ck_assert_msg(fabs(sum[2] - load) <= 1e-9 * fabs(load), "mode %d after a new fix: "
                      "reactions %.17g, load %.17g", mode, sum[2], load);
        ck_assert_double_le(fabs(sum[0]), 1e-9 * fabs(load));
        fbf_body_destroy(b);
        fbf_mesh_free(&m);
    }
}
END_TEST

/* The plate force (z) of the resting sphere (Euler, the paper's row, one increment) on the mesh m
 * whose top vertex is `top`; its displacements into u. */
static double rest_on_plate(const fbf_mesh *m, int top, double *u)
{
    fbf_body_def def = test_sphere_def(m, FBF_MODE_LINEAR);
    fbf_body *b;
    double fz;
    int plate;
    def.stepping = FBF_STEPPING_EULER, def.volume = FBF_VOLUME_PAPER;
    b = create(&def);
    ck_assert_int_eq(fbf_body_fix(b, top, FBF_AXIS_X | FBF_AXIS_Y), FBF_OK);
    plate = add_plane(b, -1.0, identity_rot);
    gravity(b, -10.0);
    ck_assert_msg(fbf_body_step(b, 1) == FBF_OK, "step: %s", fbf_body_last_error(b));
    fz = contact_of(b, plate).force[2];
    ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
    fbf_body_destroy(b);
    return fz;
}

/* Pins the contact of the pinned vertex: an axis no fix holds is pinned at vertex 0 in the
 * factor, whose row the contact then moves by the translation alone (a singular active block,
 * solved as the whole saddle system). The resting sphere renumbered so that its bottom vertex,
 * on the plate, is vertex 0 gives the same force and displacements as numbered before (1e-9). */
START_TEST(pinned_vertex_on_the_plate)
{
    fbf_mesh m = {0}, swapped;
    double u[3 * 162], us[3 * 162], pos[3 * 162], f, fs, worst = 0.0, scale = 0.0;
    int tri[3 * 320], low = 0, top = 0, i, k;
    sphere_mesh(&m);
    for (i = 1; i < 162; i++) {
        if (m.positions[3 * i + 2] < m.positions[3 * low + 2]) low = i;
        if (m.positions[3 * i + 2] > m.positions[3 * top + 2]) top = i;
    }
    ck_assert_int_ne(low, 0);
    memcpy(pos, m.positions, sizeof pos);
    for (k = 0; k < 3; k++) pos[k] = m.positions[3 * low + k], pos[3 * low + k] = m.positions[k];
    for (i = 0; i < 3 * 320; i++)
        tri[i] = m.triangles[i] == 0 ? low : m.triangles[i] == low ? 0 : m.triangles[i];
    swapped = m;
    swapped.positions = pos;
    swapped.triangles = tri;
    f = rest_on_plate(&m, top, u);
    fs = rest_on_plate(&swapped, top == 0 ? low : top, us);
    ck_assert_double_le(fabs(fs - f), 1e-9 * fabs(f));
    for (k = 0; k < 3; k++) { /* back to the first numbering */
        const double t = us[k];
        us[k] = us[3 * low + k], us[3 * low + k] = t;
    }
    for (i = 0; i < 3 * 162; i++) {
        worst = fmax(worst, fabs(us[i] - u[i]));
        scale = fmax(scale, fabs(u[i]));
    }
    ck_assert_msg(worst <= 1e-9 * scale, "renumbered: max |du| %g of %g", worst, scale);
    fbf_mesh_free(&m);
}
END_TEST

/* A body that nothing fixes, on a plate of the given friction (surface z = -1, touching its
 * bottom): a tiny gravity step (-0.01, one increment) puts the bottom on the plate, then -10 in
 * 10 increments: both steps OK, no vertex below the plate, the exact volume, no reaction
 * anywhere, a plate force down and within 1 % of the rest shape's hydrostatic load (measured
 * 0.4 %), nothing sideways, the contact forces summing to minus the plate force to 1e-9 on
 * every axis. Then -12 in 2 increments: returns the largest tangential (x, y) motion of the
 * vertices on the plate both before and after. */
static double held_on_plate(fbf_friction friction)
{
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *b;
    fbf_tool_def td = fbf_default_tool_def();
    fbf_tool_contact c;
    double r[3 * 162], f[3 * 162], f1[3 * 162], x[3 * 162], x1[3 * 162], fs[3], load, V0, scale;
    double slide = 0.0;
    int plate = -1, d, i, kept = 0;
    sphere_mesh(&m);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    def.density = 1.0;
    b = create(&def);
    V0 = fbf_body_rest_volume(b);
    load = hydrostatic_z(b, 1.0, 10.0);
    td.position[2] = -1.0;
    td.friction = friction;
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &plate), FBF_OK);
    gravity(b, -0.01);
    step_ok(b, "tiny gravity");
    ck_assert_int_ge(contact_of(b, plate).active_vertices, 1);
    ck_assert_msg(lowest_z(b) >= -1.0 - 1e-9, "tiny: lowest z %.17g", lowest_z(b));
    gravity(b, -10.0);
    ck_assert_msg(fbf_body_step(b, 10) == FBF_OK, "gravity: %s", fbf_body_last_error(b));
    c = contact_of(b, plate);
    scale = norm3(c.force);
    ck_assert(scale > 0.0);
    ck_assert_msg(lowest_z(b) >= -1.0 - 1e-9, "lowest z %.17g", lowest_z(b));
    ck_assert_msg(fabs(fbf_body_volume(b) / V0 - 1.0) <= 1e-12, "V/V0 - 1 = %g",
                  fbf_body_volume(b) / V0 - 1.0);
    ck_assert_msg(c.force[2] < 0.0 && fabs(c.force[2] / load - 1.0) <= 0.01,
                  "plate force z %.10g, rest shape's load %.10g", c.force[2], load);
    ck_assert_msg(fabs(c.force[0]) <= 1e-9 * scale && fabs(c.force[1]) <= 1e-9 * scale,
                  "plate force (%g %g %g) not along z", c.force[0], c.force[1], c.force[2]);
    ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
    ck_assert_msg(max_abs(r, 3 * 162) == 0.0, "a reaction %g with nothing fixed",
                  max_abs(r, 3 * 162));
    ck_assert_int_eq(fbf_body_get_contact_forces(b, f), FBF_OK);
    sum_forces(f, 162, fs);
    for (d = 0; d < 3; d++)
        ck_assert_msg(fabs(fs[d] + c.force[d]) <= 1e-9 * scale, "axis %d: contact sum %.17g, "
                      "plate %.17g", d, fs[d], c.force[d]);
    ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
    gravity(b, -12.0);
    ck_assert_msg(fbf_body_step(b, 2) == FBF_OK, "more gravity: %s", fbf_body_last_error(b));
    ck_assert_int_eq(fbf_body_get_positions(b, x1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_contact_forces(b, f1), FBF_OK);
    for (i = 0; i < 162; i++) {
        if (f[3 * i + 2] == 0.0 || f1[3 * i + 2] == 0.0) continue;
        slide = fmax(slide, hypot(x1[3 * i] - x[3 * i], x1[3 * i + 1] - x[3 * i + 1]));
        kept++;
    }
    ck_assert_int_gt(kept, 4);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return slide;
}

/* Pins a body held by a plate alone, nothing fixed (held_on_plate's checks), with a sticking
 * plate: the vertices on it keep their x, y to 1e-12 under more load; and, against it, that a
 * frictionless plate lets them slide outward (by more than 1e-4). */
START_TEST(held_by_a_sticking_plate_alone)
{
    const double stick = held_on_plate(FBF_FRICTION_STICK);
    const double none = held_on_plate(FBF_FRICTION_NONE);
    ck_assert_msg(stick <= 1e-12, "sticking plate: a vertex on it slid by %g", stick);
    ck_assert_msg(none > 1e-4, "frictionless plate: the vertices on it slid by only %g", none);
}
END_TEST

/* Pins that a body nothing fixes and no tool touches stays singular: with a SPHERE tool far
 * away, gravity fails the step with FBF_E_SINGULAR, a message about tools or fixing, and the
 * state unchanged; without any tool, FBF_E_SINGULAR with the message naming the axis (x). */
START_TEST(floating_without_contact_is_singular)
{
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *b;
    fbf_tool_def td = fbf_default_tool_def();
    uint64_t hash;
    fbf_status st;
    int id = -1, with_tool;
    const char *msg;
    sphere_mesh(&m);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    def.density = 1.0;
    for (with_tool = 1; with_tool >= 0; with_tool--) {
        b = create(&def);
        if (with_tool) {
            td.shape = FBF_TOOL_SPHERE, td.radius = 0.5;
            td.position[0] = td.position[1] = td.position[2] = 10.0;
            ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
        }
        gravity(b, -10.0);
        hash = fbf_body_state_hash(b);
        st = fbf_body_step(b, 1);
        msg = fbf_body_last_error(b);
        ck_assert_msg(st == FBF_E_SINGULAR, "%s tool: %s (%s)", with_tool ? "far" : "no",
                      fbf_status_string(st), msg);
        ck_assert_msg(fbf_body_state_hash(b) == hash, "the failed step changed the body");
        if (with_tool)
            ck_assert_msg(strstr(msg, "tool") || strstr(msg, "fixed"), "message: %s", msg);
        else
            ck_assert_msg(strstr(msg, "fixed in x"), "message: %s", msg);
        fbf_body_destroy(b);
    }
    fbf_mesh_free(&m);
}
END_TEST

/* Solves the dense m x m system a x = rhs (row-major, overwritten; x into rhs) by Gaussian
 * elimination with partial pivoting; 0 when a pivot vanishes. */
static int dense_solve(double *a, double *rhs, int m)
{
    int k, i, j, p;
    for (k = 0; k < m; k++) {
        p = k;
        for (i = k + 1; i < m; i++)
            if (fabs(a[i * m + k]) > fabs(a[p * m + k])) p = i;
        if (a[p * m + k] == 0.0) return 0;
        if (p != k) {
            double t;
            for (j = 0; j < m; j++) t = a[k * m + j], a[k * m + j] = a[p * m + j], a[p * m + j] = t;
            t = rhs[k], rhs[k] = rhs[p], rhs[p] = t;
        }
        for (i = k + 1; i < m; i++) {
            const double l = a[i * m + k] / a[k * m + k];
            if (l == 0.0) continue;
            for (j = k; j < m; j++) a[i * m + j] -= l * a[k * m + j];
            rhs[i] -= l * rhs[k];
        }
    }
    for (k = m - 1; k >= 0; k--) {
        double s = rhs[k];
        for (j = k + 1; j < m; j++) s -= a[k * m + j] * rhs[j];
        rhs[k] = s / a[k * m + k];
    }
    return 1;
}

#define KKT_N 42
#define KKT_PLANE (-0.7)

/* Pins the active-set answer against a reference without contact code (design/contact.md, last
 * section): the 42 icosphere (cap z >= 0.8 fixed, linear, paper volume row, Euler, ELIMINATE)
 * pushed up by a PLANE from below z = -1 to z = -0.7 in one increment (at -0.9 only the lowest
 * vertex would touch; at -0.7 three do, the nearest inactive one 1e-2 clear) is the QP
 * min 1/2 u^T K u, S . u = 0, gaps >= 0; with the library's final active set A (the vertices
 * with a contact force) it solves the KKT system [A_free -C^T; C 0] [u P; lambda] = [0; g]
 * built here from the paper layer (its A with the fixed rows and columns removed, C picking
 * u_z of the active vertices, g = -0.7 - z_rest). The displacements agree to 1e-9 relative, the
 * contact forces (along +z, on the vertex) equal lambda to 1e-9 relative, every lambda > 0 and
 * every inactive vertex is above the plane by 1e-6: the active set is the QP's. */
START_TEST(active_set_equals_dense_kkt)
{
    fbf_mesh m = {0};
    fbf_body_def def;
    fbf_body *b;
    fbf_paper p;
    double ub[3 * KKT_N], fb[3 * KKT_N], *a, *x, umax, fmaxv = 0.0, du = 0.0, dl = 0.0;
    int fixed[KKT_N], act[KKT_N], row[3 * KKT_N + 2], k = 0, nf = 0, mm, i, d, r, c, plate;
    const int N = KKT_N, n = 3 * KKT_N + 1;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_eq(m.vertex_count, N);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    def.density = 0.0;
    def.volume = FBF_VOLUME_PAPER;
    def.stepping = FBF_STEPPING_EULER;
    def.bc = FBF_BC_ELIMINATE;
    b = create(&def);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8 - 1e-9), FBF_OK);
    plate = add_plane(b, -1.001, identity_rot);
    set_pose(b, plate, 0.0, 0.0, KKT_PLANE, identity_rot);
    step_ok(b, "dense kkt");
    ck_assert_int_eq(fbf_body_get_displacements(b, ub), FBF_OK);
    ck_assert_int_eq(fbf_body_get_contact_forces(b, fb), FBF_OK);
    for (i = 0; i < N; i++) {
        fixed[i] = m.positions[3 * i + 2] >= 0.8 - 1e-9;
        if (fb[3 * i] != 0.0 || fb[3 * i + 1] != 0.0 || fb[3 * i + 2] != 0.0) act[k++] = i;
    }
    ck_assert_int_eq(k, contact_of(b, plate).active_vertices);
    ck_assert_msg(k >= 2, "only %d vertices on the plate", k);

    /* the paper's system of the rest shape */
    ck_assert_int_eq(fbf_paper_init_mesh(&p, N, m.positions, m.triangle_count, m.triangles,
                                         NULL), FBF_OK);
    p.Yx = p.Yy = p.Yz = 3.0;
    p.gamma = 3.0;
    for (i = 0; i < N; i++)
        for (d = 0; d < 3; d++) p.Fixed[i + 1 + d * N] = fixed[i];
    ck_assert_int_eq(fbf_vector_A(&p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(&p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(&p), FBF_OK);
    ck_assert_int_eq(fbf_matrix_A(&p), FBF_OK);
    for (r = 1; r <= n; r++) /* the kept unknowns: free displacements and P */
        if (r == n || !fixed[(r - 1) % N]) row[nf++] = r;
    mm = nf + k;
    a = calloc((size_t)mm * (size_t)mm, sizeof *a);
    x = calloc((size_t)mm, sizeof *x);
    ck_assert(a != NULL && x != NULL);
    for (r = 0; r < nf; r++)
        for (c = 0; c < nf; c++) a[r * mm + c] = p.A[row[r]][row[c]];
    for (c = 0; c < k; c++) {
        const int dof = act[c] + 1 + 2 * N; /* u_z of the active vertex */
        for (r = 0; r < nf && row[r] != dof; r++) continue;
        ck_assert_int_lt(r, nf);
        a[r * mm + nf + c] = -1.0;      /* lambda, the force on the vertex, moved left */
        a[(nf + c) * mm + r] = 1.0;     /* u_z = g */
        x[nf + c] = KKT_PLANE - m.positions[3 * act[c] + 2];
    }
    ck_assert(dense_solve(a, x, mm));
    umax = max_abs(ub, 3 * N);
    for (c = 0; c < k; c++) fmaxv = fmax(fmaxv, fabs(fb[3 * act[c] + 2]));
    ck_assert(umax > 0.0 && fmaxv > 0.0);
    for (r = 0; r < nf - 1; r++) {
        const int i0 = (row[r] - 1) % N, d0 = (row[r] - 1) / N;
        du = fmax(du, fabs(x[r] - ub[3 * i0 + d0]));
    }
    for (i = 0; i < N; i++)
        if (fixed[i]) du = fmax(du, max_abs(ub + 3 * i, 3));
    ck_assert_msg(du <= 1e-9 * umax, "max |u_dense - u_body| = %g (|u| %g)", du, umax);
    for (c = 0; c < k; c++) {
        const double *fi = fb + 3 * act[c];
        ck_assert_msg(x[nf + c] > 0.0, "lambda %d (vertex %d) = %g", c, act[c], x[nf + c]);
        ck_assert_msg(fi[0] == 0.0 && fi[1] == 0.0, "vertex %d: force (%g %g %g)", act[c],
                      fi[0], fi[1], fi[2]);
        dl = fmax(dl, fabs(x[nf + c] - fi[2]));
    }
    ck_assert_msg(dl <= 1e-9 * fmaxv, "max |lambda - f_z| = %g (|f| %g)", dl, fmaxv);
    for (i = 0; i < N; i++) {
        double z = m.positions[3 * i + 2];
        for (r = 0; r < nf - 1; r++)
            if (row[r] == i + 1 + 2 * N) z += x[r];
        if (fb[3 * i + 2] != 0.0) continue;
        ck_assert_msg(z >= KKT_PLANE + 1e-6, "inactive vertex %d at z = %.17g, plane at %g", i,
                      z, KKT_PLANE);
    }
    free(a);
    free(x);
    fbf_paper_free(&p);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The contact's columns are its own (issue 22): pinned beyond column_cache_bytes.
 */

/* The 642-vertex sphere under the two plates, linear mode, the column cache capped at cap. */
static fbf_body *press_body(const fbf_mesh *m, size_t cap, int *lower, int *upper)
{
    fbf_body_def def = test_sphere_def(m, FBF_MODE_LINEAR);
    fbf_body *b;
    int i;
    def.density = 0.0;
    def.column_cache_bytes = cap;
    b = create(&def);
    for (i = 0; i < m->vertex_count; i++)
        if (fabs(m->positions[3 * i + 2]) < 1e-9)
            ck_assert_int_eq(fbf_body_fix(b, i, FBF_AXIS_ALL), FBF_OK);
    *lower = add_plane(b, -1.0, identity_rot);
    *upper = add_plane(b, 1.0, flip_x_rot);
    return b;
}

/* Both plates at travel from touching, one increment; returns their active vertices. */
static int press_to(fbf_body *b, int lower, int upper, double travel)
{
    set_pose(b, lower, 0.0, 0.0, -1.0 + travel, identity_rot);
    set_pose(b, upper, 0.0, 0.0, 1.0 - travel, flip_x_rot);
    step_ok(b, "press");
    return contact_of(b, lower).active_vertices + contact_of(b, upper).active_vertices;
}

/* The vertices whose columns the contact pins now. */
static int contact_pins(const fbf_body *b)
{
    int v, count = 0;
    for (v = 1; v <= b->N; v++) count += fbf__columns_pinned(&b->columns, FBF__PIN_CONTACT, v);
    return count;
}

/* A press whose active vertices' columns are many times the cap: each vertex's columns are
 * solved once over the pressing increments (as many solves as with no cap, where nothing is
 * evicted; without the pins every solve would evict its own rows' columns and solve them
 * again), the same answer to 1e-12; the pins go when the plates leave, and a drag frame's
 * columns then keep to the cap. */
START_TEST(press_keeps_its_columns_beyond_the_cap)
{
    const double travel[] = {0.04, 0.08, 0.12, 0.16, 0.2, 0.24, 0.28, 0.282, 0.284, 0.286};
    fbf_mesh m;
    fbf_body *capped, *unlimited;
    int l1, u1, l2, u2, k, i, active = 0;
    size_t one, cap;
    double *x1, *x2, scale;
    ck_assert_int_eq(fbf_mesh_icosphere(3, 1.0, NULL, &m), FBF_OK);
    one = fbf__columns_block_bytes(m.vertex_count);
    cap = 4 * one;
    capped = press_body(&m, cap, &l1, &u1);
    unlimited = press_body(&m, SIZE_MAX, &l2, &u2);
    x1 = malloc(3 * (size_t)m.vertex_count * sizeof *x1);
    x2 = malloc(3 * (size_t)m.vertex_count * sizeof *x2);
    ck_assert(x1 && x2);
    for (k = 0; k < (int)(sizeof travel / sizeof travel[0]); k++) {
        active = press_to(capped, l1, u1, travel[k]);
        ck_assert_int_eq(press_to(unlimited, l2, u2, travel[k]), active);
        ck_assert_int_eq(capped->columns.solves, unlimited->columns.solves);
        ck_assert_uint_le(fbf__columns_unpinned_bytes(&capped->columns), cap);
    }
    ck_assert_int_gt(active, 40); /* ten times what the cap holds */
    ck_assert_int_ge(contact_pins(capped), active);
    ck_assert_uint_ge(capped->columns.pinned, (size_t)active * one);
    ck_assert_int_le(capped->columns.solves, 3 * active); /* once each, not once a solve */
    ck_assert_int_eq(fbf_body_get_positions(capped, x1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(unlimited, x2), FBF_OK);
    scale = max_abs(x2, 3 * m.vertex_count);
    for (i = 0; i < 3 * m.vertex_count; i++)
        ck_assert_msg(fabs(x1[i] - x2[i]) <= 1e-12 * scale, "entry %d: %.17g vs %.17g", i,
                      x1[i], x2[i]);

    press_to(capped, l1, u1, -0.5); /* the plates leave: their forces released, */
    ck_assert_int_eq(press_to(capped, l1, u1, -0.5), 0); /* then nothing to release */
    ck_assert_int_eq(contact_pins(capped), 0);
    ck_assert_uint_eq(capped->columns.pinned, 0);
    ck_assert_uint_le(capped->columns.held, cap);

    ck_assert_int_eq(fbf_body_remove_tool(capped, l1), FBF_OK); /* a drag frame by columns */
    ck_assert_int_eq(fbf_body_remove_tool(capped, u1), FBF_OK);
    for (k = 1; k <= 3; k++) {
        const double f[3] = {0.0, 0.0, 1e-3 * k};
        ck_assert_int_eq(fbf_body_set_force(capped, 0, f), FBF_OK);
        ck_assert_int_eq(fbf_body_set_force(capped, 1, f), FBF_OK);
        step_ok(capped, "drag");
        ck_assert_uint_le(capped->columns.held, cap);
    }
    ck_assert_int_ge(stats_now(capped).column_solves, 1);
    free(x1);
    free(x2);
    fbf_body_destroy(capped);
    fbf_body_destroy(unlimited);
    fbf_mesh_free(&m);
}
END_TEST

/* The largest |c->hf - H F_old| over the entries the contact keeps (F_old: c->hf_force, H from
 * the columns, summed over the forced vertices in order), over the largest |H F_old|; *count
 * the entries. 0 entries when what it keeps is of another factor. */
static double old_response_error(fbf_body *b, int *count)
{
    const fbf__contact *c = &b->contact;
    const size_t len = (size_t)b->p.n + 1;
    double worst = 0.0, scale = 0.0;
    int at, v, d;
    *count = 0;
    if (c->hf_generation != b->sys.generation) return 0.0;
    for (at = 1; at <= 3 * b->N; at++) {
        double sum = 0.0;
        if (c->hf_stamp[at] != c->hf_clock) continue;
        for (v = 1; v <= b->N; v++)
            for (d = 0; d < 3; d++) {
                const double f = c->hf_force[3 * (v - 1) + d];
                const double *col;
                if (f == 0.0) continue;
                ck_assert_int_eq(fbf__columns_get(&b->columns, &b->sys, &b->allocator, v, &col),
                                 FBF_OK);
                sum += f * col[d * len + (size_t)at];
            }
        worst = fmax(worst, fabs(c->hf[at] - sum));
        scale = fmax(scale, fabs(sum));
        ++*count;
    }
    return scale > 0.0 ? worst / scale : worst;
}

/* Whether a and b are at the same positions, bit for bit. */
static int same_positions(const fbf_body *a, const fbf_body *b)
{
    const size_t n = 3 * (size_t)fbf_body_vertex_count(a);
    double *x = malloc(2 * n * sizeof *x);
    int same;
    ck_assert(x);
    ck_assert_int_eq(fbf_body_get_positions(a, x), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(b, x + n), FBF_OK);
    same = !memcmp(x, x + n, n * sizeof *x);
    free(x);
    return same;
}

/* The contact keeps H F_old at its rows for the increment's later solves (the corrector, the
 * volume Newton's resolves): what it keeps is H F_old of the forces it was kept for, to 1e-12,
 * and a twin that forgets it before every increment (as after a failed step) presses to the
 * same positions, bit for bit. */
START_TEST(press_keeps_the_old_response)
{
    const double travel[] = {0.04, 0.12, 0.2, 0.28, 0.282, 0.284, 0.286};
    fbf_mesh m;
    fbf_body *kept, *forgetful;
    int l1, u1, l2, u2, k, count, checked = 0;
    ck_assert_int_eq(fbf_mesh_icosphere(3, 1.0, NULL, &m), FBF_OK);
    kept = press_body(&m, SIZE_MAX, &l1, &u1);
    forgetful = press_body(&m, SIZE_MAX, &l2, &u2);
    for (k = 0; k < (int)(sizeof travel / sizeof travel[0]); k++) {
        fbf__contact_forget(&forgetful->contact);
        ck_assert_int_eq(press_to(kept, l1, u1, travel[k]), press_to(forgetful, l2, u2, travel[k]));
        ck_assert_double_le(old_response_error(kept, &count), 1e-12);
        checked += count;
        ck_assert(same_positions(kept, forgetful));
    }
    ck_assert_int_gt(checked, 100); /* the plates' rows at the later travels */
    fbf_body_destroy(kept);
    fbf_body_destroy(forgetful);
    fbf_mesh_free(&m);
}
END_TEST

Suite *tools_suite(void)
{
    Suite *s = suite_create("tools");
    TCase *plates = tcase_create("plates"), *single = tcase_create("single");
    TCase *shapes = tcase_create("shapes"), *input = tcase_create("input");
    TCase *floating = tcase_create("floating"), *columns = tcase_create("columns");
    tcase_add_test(plates, plates_squeeze_and_release);
    tcase_add_test(plates, plates_with_the_penalty);
    tcase_add_test(plates, plates_squeeze_and_release_nonlinear);
    tcase_add_test(plates, paper_volume_returns_exactly);
    tcase_add_test(plates, contact_forces_balance);
    tcase_add_test(plates, hull_paddle_equals_plane);
    tcase_add_test(plates, press_keeps_the_old_response);
    tcase_add_test(single, one_contact_equals_prescribed_displacement);
    tcase_add_test(single, sticking_vertex_follows_the_tool);
    tcase_add_test(single, moving_sphere_probe);
    tcase_add_test(single, capsule_instrument);
    tcase_add_test(single, tool_on_fixed_vertices);
    tcase_add_test(single, partly_fixed_pole_moves_with_the_plate);
    tcase_add_test(single, partly_fixed_pole_every_solver);
    tcase_add_test(single, pole_fixed_in_z_is_held_by_its_support);
    tcase_add_test(single, pole_fixed_in_x_moves_as_a_free_one);
    tcase_add_test(shapes, shapes_box_closed_form);
    tcase_add_test(shapes, shapes_hull_matches_box);
    tcase_add_test(shapes, shapes_hull_on_its_faces);
    tcase_add_test(shapes, shapes_against_closed_forms);
    tcase_add_test(shapes, support_box_at_any_scale);
    tcase_add_test(shapes, support_ball_presses_as_the_closed_form);
    tcase_add_test(input, bad_input);
    tcase_add_test(floating, resting_on_a_plate);
    tcase_add_test(floating, reactions_carry_the_load);
    tcase_add_test(floating, pinned_vertex_on_the_plate);
    tcase_add_test(floating, held_by_a_sticking_plate_alone);
    tcase_add_test(floating, floating_without_contact_is_singular);
    tcase_add_test(floating, active_set_equals_dense_kkt);
    tcase_set_timeout(plates, 300);
    tcase_set_timeout(single, 120);
    tcase_set_timeout(shapes, 60);
    tcase_set_timeout(input, 60);
    tcase_set_timeout(floating, 60);
    tcase_add_test(columns, press_keeps_its_columns_beyond_the_cap);
    tcase_set_timeout(columns, 120);
    suite_add_tcase(s, columns);
    suite_add_tcase(s, plates);
    suite_add_tcase(s, single);
    suite_add_tcase(s, shapes);
    suite_add_tcase(s, input);
    suite_add_tcase(s, floating);
    return s;
}
