/* Issue 13, deliverable 4: the material setters (young, surface tension, density) between steps
 * against bodies created with the new constants, what each costs in factorizations, the batch
 * calls (fbf_body_set_forces, fbf_body_fix_many) against the single ones, bad entries that change
 * nothing, fbf_body_clear_forces and fbf_body_is_fixed (an internal pin is not a fix). */
#include "helpers.h"
#include "suites.h"

#include "body.h" /* the pin of an axis only tools hold (FBF__PIN) */

#include <math.h>
#include <stdint.h>
#include <string.h>

#define NV 162 /* the icosphere(2) of every test */

/* ---------------------------------------------------------------------------------------------
 * Bodies.
 */

typedef struct material {
    double young[3], gamma, density;
} material;

static const material paper_sphere = {{3.0, 3.0, 3.0}, 3.0, 1.0};

static void sphere_mesh(fbf_mesh *m)
{
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, m), FBF_OK);
    ck_assert_int_eq(m->vertex_count, NV);
}

/* The sphere hung by its cap (z >= 0.8) with material c; paper: the paper's volume row and
 * Euler increments (whose answers are linear in the stiffness), else the defaults. */
static fbf_body *sphere_body(const fbf_mesh *m, fbf_mode mode, int paper, const material *c)
{
    fbf_body_def def = test_sphere_def(m, mode);
    fbf_body *b = NULL;
    char err[256] = "";
    fbf_status st;
    memcpy(def.young, c->young, sizeof def.young);
    def.surface_tension = c->gamma;
    def.density = c->density;
    if (paper) def.volume = FBF_VOLUME_PAPER, def.stepping = FBF_STEPPING_EULER;
    st = fbf_body_create_ex(&def, &b, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "create: %s (%s)", fbf_status_string(st), err);
    ck_assert_int_eq(test_fix_z_at_least(b, m, 0.8 - 1e-9), FBF_OK);
    return b;
}

static void gravity(fbf_body *b, double gz)
{
    const double a[3] = {0.0, 0.0, gz};
    ck_assert_int_eq(fbf_body_set_acceleration(b, a), FBF_OK);
}

static void step_ok(fbf_body *b, int increments)
{
    const fbf_status st = fbf_body_step(b, increments);
    ck_assert_msg(st == FBF_OK, "step: %s (%s)", fbf_status_string(st), fbf_body_last_error(b));
}

static fbf_step_stats stats_of(const fbf_body *b)
{
    fbf_step_stats s;
    ck_assert_int_eq(fbf_body_get_stats(b, &s), FBF_OK);
    return s;
}

/* gravity gz on a and ref, then the same step on both. */
static void step_twins(fbf_body *a, fbf_body *ref, double gz, int increments)
{
    gravity(a, gz);
    gravity(ref, gz);
    step_ok(a, increments);
    step_ok(ref, increments);
}

static void free_twins(fbf_body *a, fbf_body *ref, fbf_mesh *m)
{
    fbf_body_destroy(a);
    fbf_body_destroy(ref);
    fbf_mesh_free(m);
}

/* a after calls that failed, its twin ref never called: a loaded step gives both the same bits,
 * and a factors no more than ref (a failed call kept linear mode's factor). Frees both and m. */
static void unchanged_by_failures(fbf_body *a, fbf_body *ref, fbf_mesh *m)
{
    step_twins(a, ref, -10.0, 1);
    ck_assert_int_eq(stats_of(a).refactorizations, stats_of(ref).refactorizations);
    ck_assert_uint_eq(fbf_body_state_hash(a), fbf_body_state_hash(ref));
    free_twins(a, ref, m);
}

/* The largest |displacement| component of b. */
static double largest_move(const fbf_body *b)
{
    double u[3 * NV], worst = 0.0;
    int i;
    ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
    for (i = 0; i < 3 * NV; i++) worst = fmax(worst, fabs(u[i]));
    return worst;
}

/* The displacements of a and b agree to tol of b's largest, and so do the pressures. */
static void same_state(const fbf_body *a, const fbf_body *b, double tol, const char *what)
{
    double ua[3 * NV], ub[3 * NV], worst = 0.0;
    const double scale = largest_move(b), pa = fbf_body_pressure(a), pb = fbf_body_pressure(b);
    int i;
    ck_assert_int_eq(fbf_body_get_displacements(a, ua), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(b, ub), FBF_OK);
    for (i = 0; i < 3 * NV; i++) worst = fmax(worst, fabs(ua[i] - ub[i]));
    ck_assert_msg(scale > 1e-3, "%s: the reference did not move (%g)", what, scale);
    ck_assert_msg(worst <= tol * scale, "%s: displacements differ by %.3g of %.3g (%.3g)", what,
                  worst, scale, worst / scale);
    ck_assert_msg(fabs(pa - pb) <= tol * fabs(pb), "%s: pressure %.17g, reference %.17g", what,
                  pa, pb);
}

static void message_has(const fbf_body *b, const char *part)
{
    ck_assert_msg(strstr(fbf_body_last_error(b), part), "message \"%s\" lacks \"%s\"",
                  fbf_body_last_error(b), part);
}

/* ---------------------------------------------------------------------------------------------
 * Young's modulus and surface tension.
 */

/* set_young or set_surface_tension on b (which: 0 young, 1 gamma) to c's. */
static void set_stiffness(fbf_body *b, int which, const material *c)
{
    const fbf_status st = which == 0 ? fbf_body_set_young(b, c->young)
                                     : fbf_body_set_surface_tension(b, c->gamma);
    ck_assert_int_eq(st, FBF_OK);
    ck_assert_str_eq(fbf_body_last_error(b), "");
}

/* A body of the paper's sphere (Y = gamma = 3) that has stepped once without a load (linear mode:
 * the rest matrix factored) gets `to`'s young or gamma, then steps under gravity: the same as a
 * body created with `to`, to 1e-12 (nonlinear mode: 1e-9), with one factorization in linear
 * mode (as many as the reference's in nonlinear mode); the next step, and one after setting the
 * same values again, factor nothing in linear mode. */
static void stiffness_case(fbf_mode mode, int which, const material *to)
{
    /* nonlinear mode may solve an increment by conjugate gradients (to 1e-10) */
    const double tol = mode == FBF_MODE_LINEAR ? 1e-12 : 1e-9;
    const char *what = which == 0 ? "young" : "surface tension";
    fbf_mesh m;
    fbf_body *a, *ref;
    fbf_step_stats sa, sr;
    sphere_mesh(&m);
    a = sphere_body(&m, mode, 0, &paper_sphere);
    ref = sphere_body(&m, mode, 0, to);
    step_twins(a, ref, 0.0, 1); /* no load: linear mode factors */
    if (mode == FBF_MODE_LINEAR) ck_assert_int_eq(stats_of(a).refactorizations, 1);
    set_stiffness(a, which, to);
    step_twins(a, ref, -10.0, 2);
    same_state(a, ref, tol, what);
    sa = stats_of(a);
    sr = stats_of(ref);
    if (mode == FBF_MODE_LINEAR) {
        ck_assert_int_eq(sa.refactorizations, 1);
        ck_assert_int_eq(sr.refactorizations, 0);
        set_stiffness(a, which, to); /* the same values: nothing to factor */
        gravity(a, -12.0);
        step_ok(a, 1);
        ck_assert_int_eq(stats_of(a).refactorizations, 0);
    } else {
        ck_assert_int_eq(sa.refactorizations, sr.refactorizations);
    }
    free_twins(a, ref, &m);
}

START_TEST(young_equals_created_linear)
{
    static const material to = {{6.0, 4.0, 5.0}, 3.0, 1.0}; /* each axis its own */
    stiffness_case(FBF_MODE_LINEAR, 0, &to);
}
END_TEST

START_TEST(young_equals_created_nonlinear)
{
    static const material to = {{6.0, 4.0, 5.0}, 3.0, 1.0};
    stiffness_case(FBF_MODE_NONLINEAR, 0, &to);
}
END_TEST

START_TEST(surface_tension_equals_created)
{
    static const material to = {{3.0, 3.0, 3.0}, 5.0, 1.0};
    stiffness_case(FBF_MODE_LINEAR, 1, &to);
    stiffness_case(FBF_MODE_NONLINEAR, 1, &to);
}
END_TEST

/* Young's modulus doubled between two loaded steps (gamma = 0, the paper's row, Euler: the
 * increment's displacement is inversely proportional to Y, its pressure independent of it):
 * the second step moves the body half as far as a body that kept Y does, with the same
 * pressure increment; the shape reached before stays. Linear mode also keeps the reactions
 * taken with the old matrix (read right after the change, they are those before it). */
static void young_between_loaded_steps(fbf_mode mode, double tol)
{
    static const material soft = {{3.0, 3.0, 3.0}, 0.0, 1.0};
    static const double twice[3] = {6.0, 6.0, 6.0};
    fbf_mesh m;
    fbf_body *a, *ref;
    double before[3 * NV], ua[3 * NV], ur[3 * NV], r0[3 * NV], r1[3 * NV], worst = 0.0, scale = 0.0;
    double p0;
    int i;
    sphere_mesh(&m);
    a = sphere_body(&m, mode, 1, &soft);
    ref = sphere_body(&m, mode, 1, &soft);
    step_twins(a, ref, -0.5, 1);
    ck_assert_int_eq(fbf_body_get_displacements(a, before), FBF_OK);
    ck_assert_int_eq(fbf_body_get_reactions(a, r0), FBF_OK);
    p0 = fbf_body_pressure(a);
    ck_assert_int_eq(fbf_body_set_young(a, twice), FBF_OK);
    ck_assert_int_eq(fbf_body_get_reactions(a, r1), FBF_OK);
    for (i = 0; i < 3 * NV; i++) {
        worst = fmax(worst, fabs(r1[i] - r0[i]));
        scale = fmax(scale, fabs(r0[i]));
    }
    ck_assert_msg(worst <= 1e-12 * scale, "reactions moved by %g of %g with the modulus", worst,
                  scale);
    ck_assert_uint_eq(fbf_body_state_hash(a), fbf_body_state_hash(ref)); /* the shape stays */
    step_twins(a, ref, -1.0, 1);
    if (mode == FBF_MODE_LINEAR) ck_assert_int_eq(stats_of(a).refactorizations, 1);
    ck_assert_int_eq(fbf_body_get_displacements(a, ua), FBF_OK);
    ck_assert_int_eq(fbf_body_get_displacements(ref, ur), FBF_OK);
    worst = scale = 0.0;
    for (i = 0; i < 3 * NV; i++) {
        const double da = ua[i] - before[i], dr = ur[i] - before[i];
        worst = fmax(worst, fabs(da - 0.5 * dr));
        scale = fmax(scale, fabs(dr));
    }
    ck_assert_msg(scale > 1e-3 && worst <= tol * scale, "mode %d: the stiffer increment is off "
                  "half the softer one by %.3g of %.3g", (int)mode, worst, scale);
    ck_assert_double_le(fabs((fbf_body_pressure(a) - p0) - (fbf_body_pressure(ref) - p0)),
                        tol * fabs(fbf_body_pressure(ref) - p0));
    free_twins(a, ref, &m);
}

START_TEST(young_between_loaded_steps_linear)
{
    young_between_loaded_steps(FBF_MODE_LINEAR, 1e-12);
}
END_TEST

START_TEST(young_between_loaded_steps_nonlinear)
{
    young_between_loaded_steps(FBF_MODE_NONLINEAR, 1e-9);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Density.
 */

/* Set before the first step (one increment): the same as a body created with it. */
START_TEST(density_before_a_step_equals_created)
{
    static const material heavy = {{3.0, 3.0, 3.0}, 3.0, 2.0};
    int mode;
    for (mode = 0; mode < 2; mode++) {
        fbf_mesh m;
        fbf_body *a, *ref;
        sphere_mesh(&m);
        a = sphere_body(&m, (fbf_mode)mode, 0, &paper_sphere);
        ref = sphere_body(&m, (fbf_mode)mode, 0, &heavy);
        ck_assert_int_eq(fbf_body_set_density(a, 2.0), FBF_OK);
        step_twins(a, ref, -3.0, 1);
        same_state(a, ref, 1e-12, "density before a step");
        free_twins(a, ref, &m);
    }
}
END_TEST

/* The hydrostatic load is rho h(a), h linear in a: doubling rho under a held acceleration moves
 * the body as doubling the acceleration does (one increment: the same load to the bit; three:
 * to rounding), in both modes and both schemes; linear mode factors nothing for it. */
START_TEST(density_between_steps_equals_scaled_gravity)
{
    int mode, paper, n;
    for (mode = 0; mode < 2; mode++)
        for (paper = 0; paper < 2; paper++)
            for (n = 1; n <= 3; n += 2) {
                fbf_mesh m;
                fbf_body *a, *ref;
                sphere_mesh(&m);
                a = sphere_body(&m, (fbf_mode)mode, paper, &paper_sphere);
                ref = sphere_body(&m, (fbf_mode)mode, paper, &paper_sphere);
                step_twins(a, ref, -5.0, 1);
                ck_assert_int_eq(fbf_body_set_density(a, 2.0), FBF_OK);
                ck_assert_str_eq(fbf_body_last_error(a), "");
                gravity(ref, -10.0);
                step_ok(a, n);
                step_ok(ref, n);
                if (mode == FBF_MODE_LINEAR) ck_assert_int_eq(stats_of(a).refactorizations, 0);
                same_state(a, ref, mode == FBF_MODE_LINEAR ? 1e-12 : 1e-9,
                           "density twice, gravity held");
                free_twins(a, ref, &m);
            }
}
END_TEST

static int cancel_now; /* cancel_at_first stops the step while it is nonzero */
static int cancel_at_first(int done, int total, void *user)
{
    (void)done, (void)total, (void)user;
    return cancel_now;
}

/* A step that fails after one of its two increments rolls the applied density back with the
 * rest: the retried step ends where a body that never failed does (bit for bit). */
START_TEST(density_rolls_back_with_a_failed_step)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b[2];
    uint64_t before;
    int k;
    sphere_mesh(&m);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    def.progress = cancel_at_first;
    for (k = 0; k < 2; k++) {
        ck_assert_int_eq(fbf_body_create(&def, &b[k]), FBF_OK);
        ck_assert_int_eq(test_fix_z_at_least(b[k], &m, 0.8 - 1e-9), FBF_OK);
        gravity(b[k], -5.0);
        step_ok(b[k], 1);
        ck_assert_int_eq(fbf_body_set_density(b[k], 2.0), FBF_OK);
    }
    before = fbf_body_state_hash(b[0]);
    cancel_now = 1;
    ck_assert_int_eq(fbf_body_step(b[0], 2), FBF_E_CANCELLED);
    cancel_now = 0;
    ck_assert_uint_eq(fbf_body_state_hash(b[0]), before);
    step_ok(b[0], 2);
    step_ok(b[1], 2);
    ck_assert_uint_eq(fbf_body_state_hash(b[0]), fbf_body_state_hash(b[1]));
    same_state(b[0], b[1], 0.0, "after a failed step");
    for (k = 0; k < 2; k++) fbf_body_destroy(b[k]);
    fbf_mesh_free(&m);
}
END_TEST

/* fbf_body_reset keeps a density set, with nothing of it applied: the next step from rest is a
 * created body's. */
START_TEST(density_kept_by_reset)
{
    static const material heavy = {{3.0, 3.0, 3.0}, 3.0, 2.0};
    fbf_mesh m;
    fbf_body *a, *ref;
    sphere_mesh(&m);
    a = sphere_body(&m, FBF_MODE_LINEAR, 0, &paper_sphere);
    ref = sphere_body(&m, FBF_MODE_LINEAR, 0, &heavy);
    gravity(a, -3.0);
    step_ok(a, 2);
    ck_assert_int_eq(fbf_body_set_density(a, 2.0), FBF_OK);
    ck_assert_int_eq(fbf_body_reset(a), FBF_OK);
    step_twins(a, ref, -3.0, 2);
    same_state(a, ref, 1e-12, "density after a reset");
    free_twins(a, ref, &m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Forces.
 */

static const int force_vertices[4] = {5, 7, 5, 20};
static const double force_values[12] = {0.1, 0.0, -0.2, -0.1, 0.3, 0.0,
                                        0.0, 0.2, -0.4, 0.05, 0.05, 0.05};

/* A batch (a vertex listed twice takes its last force) is the same as the single calls in order;
 * count 0 with NULL arrays changes nothing and succeeds. */
START_TEST(set_forces_equals_set_force_calls)
{
    int mode;
    for (mode = 0; mode < 2; mode++) {
        fbf_mesh m;
        fbf_body *a, *ref;
        int k;
        sphere_mesh(&m);
        a = sphere_body(&m, (fbf_mode)mode, 0, &paper_sphere);
        ref = sphere_body(&m, (fbf_mode)mode, 0, &paper_sphere);
        ck_assert_int_eq(fbf_body_set_forces(a, 0, NULL, NULL), FBF_OK);
        ck_assert_int_eq(fbf_body_set_forces(a, 4, force_vertices, force_values), FBF_OK);
        ck_assert_str_eq(fbf_body_last_error(a), "");
        for (k = 0; k < 4; k++)
            ck_assert_int_eq(fbf_body_set_force(ref, force_vertices[k], force_values + 3 * k),
                             FBF_OK);
        step_twins(a, ref, -5.0, 2);
        ck_assert_uint_eq(fbf_body_state_hash(a), fbf_body_state_hash(ref));
        ck_assert_double_gt(largest_move(a), 1e-3);
        free_twins(a, ref, &m);
    }
}
END_TEST

/* Every bad batch fails with a message naming the first bad entry and its vertex, and leaves
 * the targets as they were (its good entries before the bad one included): a step afterwards
 * gives the bits of a body never called. */
START_TEST(set_forces_bad_entry_changes_nothing)
{
    const int out_of_range[3] = {3, 8, NV + 5}, negative[2] = {-1, 3}, fine[3] = {3, 8, 9};
    double f[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    fbf_mesh m;
    fbf_body *a, *ref;
    sphere_mesh(&m);
    a = sphere_body(&m, FBF_MODE_LINEAR, 0, &paper_sphere);
    ref = sphere_body(&m, FBF_MODE_LINEAR, 0, &paper_sphere);
    ck_assert_int_eq(fbf_body_set_forces(a, 3, out_of_range, f), FBF_E_INVALID_ARGUMENT);
    message_has(a, "entry 2");
    message_has(a, "vertex 167");
    ck_assert_int_eq(fbf_body_set_forces(a, 2, negative, f), FBF_E_INVALID_ARGUMENT);
    message_has(a, "entry 0: vertex -1");
    f[4] = NAN;
    ck_assert_int_eq(fbf_body_set_forces(a, 3, fine, f), FBF_E_NOT_FINITE);
    message_has(a, "entry 1");
    message_has(a, "vertex 8");
    f[4] = 1.0, f[8] = INFINITY;
    ck_assert_int_eq(fbf_body_set_forces(a, 3, fine, f), FBF_E_NOT_FINITE);
    message_has(a, "entry 2");
    f[8] = 1.0;
    ck_assert_int_eq(fbf_body_set_forces(a, -1, fine, f), FBF_E_INVALID_ARGUMENT);
    message_has(a, "count = -1");
    ck_assert_int_eq(fbf_body_set_forces(a, 3, NULL, f), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_set_forces(a, 3, fine, NULL), FBF_E_INVALID_ARGUMENT);
    message_has(a, "forces is NULL");
    ck_assert_int_eq(fbf_body_set_force(a, NV, f), FBF_E_INVALID_ARGUMENT); /* single: no entry */
    ck_assert_ptr_null(strstr(fbf_body_last_error(a), "entry"));
    message_has(a, "vertex 162");
    unchanged_by_failures(a, ref, &m);
}
END_TEST

/* Linear mode, the paper's scheme: forces applied in a step and cleared in the next return the
 * body to its rest shape (to rounding); the forces are released, not kept. */
START_TEST(clear_forces_returns_to_rest)
{
    fbf_mesh m;
    fbf_body *b;
    double loaded;
    sphere_mesh(&m);
    b = sphere_body(&m, FBF_MODE_LINEAR, 1, &paper_sphere);
    ck_assert_int_eq(fbf_body_clear_forces(b), FBF_OK); /* none yet */
    ck_assert_int_eq(fbf_body_set_forces(b, 4, force_vertices, force_values), FBF_OK);
    step_ok(b, 1);
    loaded = largest_move(b);
    ck_assert_double_gt(loaded, 1e-3);
    ck_assert_int_eq(fbf_body_clear_forces(b), FBF_OK);
    ck_assert_str_eq(fbf_body_last_error(b), "");
    step_ok(b, 1);
    ck_assert_msg(largest_move(b) <= 1e-12 * loaded, "%g left of %g", largest_move(b), loaded);
    step_ok(b, 1); /* nothing applied any more: nothing moves */
    ck_assert_msg(largest_move(b) <= 1e-12 * loaded, "%g left of %g", largest_move(b), loaded);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Fixes.
 */

/* The cap's vertices (z >= 0.8) into v; their count. */
static int cap_vertices(const fbf_mesh *m, int *v)
{
    int i, n = 0;
    for (i = 0; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] >= 0.8 - 1e-9) v[n++] = i;
    return n;
}

/* A free body (nothing fixed) of the paper's sphere. */
static fbf_body *free_body(const fbf_mesh *m, fbf_mode mode)
{
    fbf_body_def def = test_sphere_def(m, mode);
    fbf_body *b = NULL;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    return b;
}

/* fix_many is the fix calls: the cap in one batch, then (after a loaded step, so that linear
 * mode folds its reactions) two low vertices in x; the bits and the reactions agree. */
START_TEST(fix_many_equals_fix_calls)
{
    int mode;
    for (mode = 0; mode < 2; mode++) {
        fbf_mesh m;
        fbf_body *a, *ref;
        int cap[NV], n, k, low[2] = {0, 0};
        double ra[3 * NV], rr[3 * NV];
        sphere_mesh(&m);
        n = cap_vertices(&m, cap);
        ck_assert_int_gt(n, 3);
        for (k = 0; k < NV; k++) /* the lowest vertex, and the next lowest */
            if (m.positions[3 * k + 2] < m.positions[3 * low[0] + 2]) low[0] = k;
        low[1] = low[0] == 0 ? 1 : 0;
        for (k = 0; k < NV; k++)
            if (k != low[0] && m.positions[3 * k + 2] < m.positions[3 * low[1] + 2]) low[1] = k;
        a = free_body(&m, (fbf_mode)mode);
        ref = free_body(&m, (fbf_mode)mode);
        ck_assert_int_eq(fbf_body_fix_many(a, n, cap, FBF_AXIS_ALL), FBF_OK);
        ck_assert_str_eq(fbf_body_last_error(a), "");
        for (k = 0; k < n; k++) ck_assert_int_eq(fbf_body_fix(ref, cap[k], FBF_AXIS_ALL), FBF_OK);
        step_twins(a, ref, -10.0, 1);
        ck_assert_uint_eq(fbf_body_state_hash(a), fbf_body_state_hash(ref));
        ck_assert_int_eq(fbf_body_fix_many(a, 2, low, FBF_AXIS_X), FBF_OK);
        for (k = 0; k < 2; k++) ck_assert_int_eq(fbf_body_fix(ref, low[k], FBF_AXIS_X), FBF_OK);
        for (k = 0; k < NV; k++)
            ck_assert_int_eq(fbf_body_is_fixed(a, k), fbf_body_is_fixed(ref, k));
        ck_assert_int_eq(fbf_body_is_fixed(a, low[1]), FBF_AXIS_X);
        step_twins(a, ref, -12.0, 1);
        ck_assert_uint_eq(fbf_body_state_hash(a), fbf_body_state_hash(ref));
        ck_assert_int_eq(fbf_body_get_reactions(a, ra), FBF_OK);
        ck_assert_int_eq(fbf_body_get_reactions(ref, rr), FBF_OK);
        ck_assert_int_eq(memcmp(ra, rr, sizeof ra), 0);
        free_twins(a, ref, &m);
    }
}
END_TEST

/* A bad batch (a vertex out of range at entry 2, unknown axis bits, a negative count, NULL
 * vertices) fails naming it and changes nothing: no vertex fixed, the factor kept (linear mode
 * factors nothing at the next step), the bits of a body never called. */
START_TEST(fix_many_bad_entry_changes_nothing)
{
    fbf_mesh m;
    fbf_body *a, *ref;
    int bad[3] = {10, 11, NV}, free_pair[2] = {10, 11};
    sphere_mesh(&m);
    ck_assert(m.positions[3 * 10 + 2] < 0.8 && m.positions[3 * 11 + 2] < 0.8);
    a = sphere_body(&m, FBF_MODE_LINEAR, 0, &paper_sphere);
    ref = sphere_body(&m, FBF_MODE_LINEAR, 0, &paper_sphere);
    step_twins(a, ref, 0.0, 1); /* no load: linear mode factors */
    ck_assert_int_eq(fbf_body_fix_many(a, 3, bad, FBF_AXIS_ALL), FBF_E_INVALID_ARGUMENT);
    message_has(a, "entry 2: vertex 162 is out of range");
    ck_assert_int_eq(fbf_body_is_fixed(a, 10), 0);
    ck_assert_int_eq(fbf_body_fix_many(a, 2, free_pair, 8u), FBF_E_INVALID_ARGUMENT);
    message_has(a, "axis bits 8");
    ck_assert_int_eq(fbf_body_fix_many(a, -2, free_pair, FBF_AXIS_X), FBF_E_INVALID_ARGUMENT);
    message_has(a, "count = -2");
    ck_assert_int_eq(fbf_body_fix_many(a, 2, NULL, FBF_AXIS_X), FBF_E_INVALID_ARGUMENT);
    message_has(a, "vertices is NULL");
    ck_assert_int_eq(fbf_body_fix_many(a, 0, NULL, FBF_AXIS_X), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(a, -3, FBF_AXIS_X), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(strstr(fbf_body_last_error(a), "entry"));
    ck_assert_int_eq(fbf_body_is_fixed(a, 10) | fbf_body_is_fixed(a, 11), 0);
    unchanged_by_failures(a, ref, &m);
}
END_TEST

START_TEST(is_fixed_reports_the_host_bits)
{
    fbf_mesh m;
    fbf_body *b;
    const int some[3] = {4, 9, 4};
    sphere_mesh(&m);
    b = free_body(&m, FBF_MODE_LINEAR);
    ck_assert_int_eq(fbf_body_is_fixed(b, 4), 0);
    ck_assert_int_eq(fbf_body_fix(b, 4, FBF_AXIS_X | FBF_AXIS_Z), FBF_OK);
    ck_assert_int_eq(fbf_body_is_fixed(b, 4), FBF_AXIS_X | FBF_AXIS_Z);
    ck_assert_int_eq(fbf_body_fix_many(b, 3, some, FBF_AXIS_Y), FBF_OK);
    ck_assert_int_eq(fbf_body_is_fixed(b, 4), FBF_AXIS_Y);
    ck_assert_int_eq(fbf_body_is_fixed(b, 9), FBF_AXIS_Y);
    ck_assert_int_eq(fbf_body_fix(b, 9, 0), FBF_OK);
    ck_assert_int_eq(fbf_body_is_fixed(b, 9), 0);
    ck_assert_int_eq(fbf_body_fix(b, 9, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_is_fixed(b, 9), FBF_AXIS_ALL);
    ck_assert_int_eq(fbf_body_is_fixed(b, -1), 0);
    ck_assert_int_eq(fbf_body_is_fixed(b, NV), 0);
    ck_assert_int_eq(fbf_body_is_fixed(NULL, 0), 0);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* A body held in z by a plate alone (its top vertex fixed in x and y): the step pins vertex 0 in
 * z (FBF__PIN), which is not the host's fix; fixing that axis on it makes it one, and the pin
 * goes. */
START_TEST(pin_is_not_a_fix)
{
    fbf_mesh m;
    fbf_body *b;
    fbf_tool_def td = fbf_default_tool_def();
    double ztop = -HUGE_VAL;
    int top = -1, id = -1, i, pinned;
    sphere_mesh(&m);
    for (i = 0; i < NV; i++)
        if (m.positions[3 * i + 2] > ztop) ztop = m.positions[3 * i + 2], top = i;
    b = free_body(&m, FBF_MODE_LINEAR);
    ck_assert_int_eq(fbf_body_fix(b, top, FBF_AXIS_X | FBF_AXIS_Y), FBF_OK);
    td.shape = FBF_TOOL_PLANE;
    td.position[2] = -1.0;
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
    gravity(b, -10.0);
    step_ok(b, 1);
    ck_assert_int_gt(b->pin[2], 0); /* the internal pin this test is about */
    pinned = b->pin[2] - 1;
    ck_assert_int_ne(pinned, top);
    ck_assert_int_eq(b->p.Fixed[b->pin[2] + 2 * NV], FBF__PIN);
    ck_assert_int_eq(fbf_body_is_fixed(b, pinned), 0);
    ck_assert_int_eq(fbf_body_is_fixed(b, top), FBF_AXIS_X | FBF_AXIS_Y);
    ck_assert_int_eq(fbf_body_fix_many(b, 1, &pinned, FBF_AXIS_Z), FBF_OK);
    ck_assert_int_eq(fbf_body_is_fixed(b, pinned), FBF_AXIS_Z);
    ck_assert_int_eq(b->pin[2], 0);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Bad input.
 */

START_TEST(null_body_everywhere)
{
    const double y[3] = {1.0, 1.0, 1.0};
    const int v = 0;
    ck_assert_int_eq(fbf_body_set_young(NULL, y), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_set_surface_tension(NULL, 1.0), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_set_density(NULL, 1.0), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_set_forces(NULL, 1, &v, y), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_set_forces(NULL, 0, NULL, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_clear_forces(NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_fix_many(NULL, 1, &v, FBF_AXIS_ALL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_fix_many(NULL, 0, NULL, FBF_AXIS_ALL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_is_fixed(NULL, 0), 0);
}
END_TEST

/* Bad constants fail with a message naming them and change nothing: the factor is kept (linear
 * mode factors nothing at the next step) and the step gives the bits of a body never called. */
START_TEST(bad_material_changes_nothing)
{
    static const double negative[3] = {3.0, -1.0, 3.0}, zero[3] = {0.0, 3.0, 3.0};
    const double not_finite[3] = {3.0, 3.0, NAN}, infinite[3] = {INFINITY, 3.0, 3.0};
    fbf_mesh m;
    fbf_body *a, *ref;
    sphere_mesh(&m);
    a = sphere_body(&m, FBF_MODE_LINEAR, 0, &paper_sphere);
    ref = sphere_body(&m, FBF_MODE_LINEAR, 0, &paper_sphere);
    step_twins(a, ref, -5.0, 1);
    ck_assert_int_eq(fbf_body_set_young(a, NULL), FBF_E_INVALID_ARGUMENT);
    message_has(a, "young is NULL");
    ck_assert_int_eq(fbf_body_set_young(a, negative), FBF_E_INVALID_ARGUMENT);
    message_has(a, "young[1] = -1: must be > 0");
    ck_assert_int_eq(fbf_body_set_young(a, zero), FBF_E_INVALID_ARGUMENT);
    message_has(a, "young[0]");
    ck_assert_int_eq(fbf_body_set_young(a, not_finite), FBF_E_NOT_FINITE);
    message_has(a, "young[2]");
    ck_assert_int_eq(fbf_body_set_young(a, infinite), FBF_E_NOT_FINITE);
    message_has(a, "young[0]");
    ck_assert_int_eq(fbf_body_set_surface_tension(a, -0.5), FBF_E_INVALID_ARGUMENT);
    message_has(a, "surface_tension = -0.5");
    ck_assert_int_eq(fbf_body_set_surface_tension(a, NAN), FBF_E_NOT_FINITE);
    message_has(a, "surface_tension");
    ck_assert_int_eq(fbf_body_set_density(a, -1.0), FBF_E_INVALID_ARGUMENT);
    message_has(a, "density = -1");
    ck_assert_int_eq(fbf_body_set_density(a, INFINITY), FBF_E_NOT_FINITE);
    message_has(a, "density");
    unchanged_by_failures(a, ref, &m);
}
END_TEST

Suite *setters_suite(void)
{
    Suite *s = suite_create("setters");
    TCase *material_tc = tcase_create("material"), *batch = tcase_create("batch");
    TCase *bad = tcase_create("bad_input");
    tcase_add_test(material_tc, young_equals_created_linear);
    tcase_add_test(material_tc, young_equals_created_nonlinear);
    tcase_add_test(material_tc, surface_tension_equals_created);
    tcase_add_test(material_tc, young_between_loaded_steps_linear);
    tcase_add_test(material_tc, young_between_loaded_steps_nonlinear);
    tcase_add_test(material_tc, density_before_a_step_equals_created);
    tcase_add_test(material_tc, density_between_steps_equals_scaled_gravity);
    tcase_add_test(material_tc, density_rolls_back_with_a_failed_step);
    tcase_add_test(material_tc, density_kept_by_reset);
    tcase_add_test(batch, set_forces_equals_set_force_calls);
    tcase_add_test(batch, set_forces_bad_entry_changes_nothing);
    tcase_add_test(batch, clear_forces_returns_to_rest);
    tcase_add_test(batch, fix_many_equals_fix_calls);
    tcase_add_test(batch, fix_many_bad_entry_changes_nothing);
    tcase_add_test(batch, is_fixed_reports_the_host_bits);
    tcase_add_test(batch, pin_is_not_a_fix);
    tcase_add_test(bad, null_body_everywhere);
    tcase_add_test(bad, bad_material_changes_nothing);
    tcase_set_timeout(material_tc, 300);
    tcase_set_timeout(batch, 300);
    tcase_set_timeout(bad, 60);
    suite_add_tcase(s, material_tc);
    suite_add_tcase(s, batch);
    suite_add_tcase(s, bad);
    return s;
}
