/* Issue 20 item 2, grabbing a patch (fbf_body_grab and its calls): the drag of liver2 by 9 % of
 * its height held by a patch of two edge lengths in a frame loop (linear mode without a
 * factorization, nonlinear mode), the patch's prescription, its force, its release, the grab in
 * the state (clone, reset, a failed step), with tools, the refusals and every allocation. */
#include "helpers.h"
#include "suites.h"

#include "body.h" /* the rows a grab's frames keep (constraints.builds) */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * Scenes.
 */

/* liver2 as examples/drag.c holds it: y up, its lowest 5 % fixed, gravity -10 y, settled. */
typedef struct liver {
    fbf_mesh m;
    double lo, hi, edge; /* y range, mean edge length */
    int top;             /* the highest vertex: the grab point */
} liver;

static void load_liver(liver *L)
{
    char path[1024], err[256] = "";
    fbf_status st = fbf_mesh_load_obj(test_mesh_path("liver2.obj", path, sizeof path), NULL,
                                      &L->m, err, sizeof err);
    double sum = 0.0;
    int i, t, c, k;
    ck_assert_msg(st == FBF_OK, "liver2: %s (%s)", fbf_status_string(st), err);
    L->lo = HUGE_VAL, L->hi = -HUGE_VAL, L->top = 0;
    for (i = 0; i < L->m.vertex_count; i++) {
        const double y = L->m.positions[3 * i + 1];
        L->lo = fmin(L->lo, y);
        if (y > L->hi) L->hi = y, L->top = i;
    }
    for (t = 0; t < L->m.triangle_count; t++) /* each edge twice, from its two triangles */
        for (c = 0; c < 3; c++) {
            const int a = L->m.triangles[3 * t + c], b = L->m.triangles[3 * t + (c + 1) % 3];
            double e2 = 0.0;
            for (k = 0; k < 3; k++) {
                const double d = L->m.positions[3 * a + k] - L->m.positions[3 * b + k];
                e2 += d * d;
            }
            sum += sqrt(e2);
        }
    L->edge = sum / (3.0 * L->m.triangle_count);
}

static void step_ok(fbf_body *b, int increments, const char *what)
{
    const fbf_status st = fbf_body_step(b, increments);
    ck_assert_msg(st == FBF_OK, "%s: %s (%s)", what, fbf_status_string(st),
                  fbf_body_get_last_error(b));
}

/* examples/drag.c's body (culled, BLOCK, Y = 30, gamma = 3), held and settled; cull 0 leaves
 * every fiber (no culling to wait for, where the test is not about the drag itself). */
static fbf_body *liver_body(const liver *L, fbf_mode mode, int cull)
{
    fbf_body_def def = test_def_for_mesh(&L->m);
    const double gravity[3] = {0.0, -10.0, 0.0};
    fbf_body *b = NULL;
    char err[256] = "";
    fbf_status st;
    int i;
    def.young[0] = def.young[1] = def.young[2] = 30.0;
    def.surface_tension = 3.0;
    def.cull_concave = cull;
    def.solver = FBF_SOLVER_BLOCK;
    def.mode = mode;
    st = fbf_body_create_ex(&def, &b, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "liver2: %s (%s)", fbf_status_string(st), err);
    for (i = 0; i < L->m.vertex_count; i++)
        if (L->m.positions[3 * i + 1] <= L->lo + 0.05 * (L->hi - L->lo))
            ck_assert_int_eq(fbf_body_fix(b, i, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, gravity), FBF_OK);
    step_ok(b, 4, "settling");
    return b;
}


/* The grab's vertices and weights (malloc'ed; *count of them). */
static int *grab_vertices(const fbf_body *b, int id, double **weights, int *count)
{
    int *v, again;
    ck_assert_int_eq(fbf_body_get_grab_vertices(b, id, 0, NULL, NULL, count), FBF_OK);
    ck_assert_int_gt(*count, 0);
    v = malloc((size_t)*count * sizeof *v);
    *weights = malloc((size_t)*count * sizeof **weights);
    ck_assert(v && *weights);
    ck_assert_int_eq(fbf_body_get_grab_vertices(b, id, *count, v, *weights, &again), FBF_OK);
    ck_assert_int_eq(again, *count);
    return v;
}

/* The largest distance of a held vertex from where the grab prescribes it: x0 (all positions
 * at the grab) + w d. */
static double off_prescription(const fbf_body *b, int id, const double *x0, const double d[3])
{
    double *x = test_positions(b), *w, worst = 0.0;
    int count, *v = grab_vertices(b, id, &w, &count), j, k;
    for (j = 0; j < count; j++)
        for (k = 0; k < 3; k++)
            worst = fmax(worst, fabs(x[3 * v[j] + k] - (x0[3 * v[j] + k] + w[j] * d[k])));
    free(x), free(v), free(w);
    return worst;
}

/* Minus the sum of the grab's vertices' reactions (fbf_body_get_reactions). */
static void minus_reactions(const fbf_body *b, int id, double out[3])
{
    double *r = malloc(3 * (size_t)fbf_body_get_vertex_count(b) * sizeof *r), *w;
    int count, *v = grab_vertices(b, id, &w, &count), j, k;
    ck_assert_ptr_nonnull(r);
    ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
    out[0] = out[1] = out[2] = 0.0;
    for (j = 0; j < count; j++)
        for (k = 0; k < 3; k++) out[k] -= r[3 * v[j] + k];
    free(r), free(v), free(w);
}

/* The grab's force equals minus its vertices' reactions to rounding; returns it in f. */
static void force_is_the_reactions(const fbf_body *b, int id, double f[3], const char *what)
{
    double r[3];
    int k;
    ck_assert_int_eq(fbf_body_get_grab_force(b, id, f), FBF_OK);
    minus_reactions(b, id, r);
    for (k = 0; k < 3; k++)
        ck_assert_msg(fabs(f[k] - r[k]) <= 1e-10 * (fabs(r[0]) + fabs(r[1]) + fabs(r[2])),
                      "%s: force %c %.17g, minus the reactions %.17g", what, "xyz"[k], f[k],
                      r[k]);
}

static int refactorizations(const fbf_body *b)
{
    fbf_step_stats s;
    ck_assert_int_eq(fbf_body_get_stats(b, &s), FBF_OK);
    return s.refactorizations;
}

/* ---------------------------------------------------------------------------------------------
 * 1. The drag: liver2's top grabbed by a patch of two edge lengths and dragged sideways
 * to 9 % of its height, one fbf_body_step(b, 1) a frame. Measured (2-core machine, shared):
 * linear 0.4 ms a frame (the first, which solves the 12 vertices' columns, 5 ms), no
 * factorization, the patch 1e-14 of the height from its prescription, the grab's force
 * (0.191, -0.011, -0.0008) equal to minus its reactions, 10 us to read; after the release one
 * step puts the body back to 3e-13 of the height. Nonlinear mode: 100 ms a frame (CG on the
 * culled matrix), so 10 frames (2 s) instead of 200.
 */

static int column_solves(const fbf_body *b)
{
    fbf_step_stats s;
    ck_assert_int_eq(fbf_body_get_stats(b, &s), FBF_OK);
    return s.column_solves;
}

/* Drags b's grab of the top by `fraction` of the height in x over `frames` frames; every frame
 * must succeed; returns the refactorizations summed, and the frames that went by the response
 * columns in *by_columns (NULL: not wanted). d: the displacement reached. */
static int drag(fbf_body *b, const liver *L, int id, double fraction, int frames, double d[3],
                int *by_columns)
{
    int f, refactored = 0;
    char what[64];
    if (by_columns) *by_columns = 0;
    for (f = 1; f <= frames; f++) {
        d[0] = fraction * (L->hi - L->lo) * f / frames, d[1] = d[2] = 0.0;
        ck_assert_int_eq(fbf_body_move_grab(b, id, d), FBF_OK);
        snprintf(what, sizeof what, "frame %d of %d", f, frames);
        step_ok(b, 1, what);
        refactored += refactorizations(b);
        if (by_columns) *by_columns += column_solves(b) > 0;
    }
    return refactored;
}

/* The drag of b (settled) by a grab of falloff, then its release; in linear mode without a
 * factorization and back to where the body was to 1e-10 of the height, in nonlinear mode to
 * back_tolerance of it (a drag the release would not undo stays 9 % away). */
static void liver_drag(const liver *L, fbf_body *b, int linear, fbf_grab_falloff falloff,
                       int frames, double back_tolerance)
{
    const double H = L->hi - L->lo;
    double *x0 = test_positions(b), *x, d[3], f[3];
    int id = -1, refactored, by_columns;
    ck_assert_int_eq(fbf_body_grab_ex(b, x0 + 3 * L->top, 2.0 * L->edge, falloff, &id),
                     FBF_OK);
    refactored = drag(b, L, id, 0.09, frames, d, &by_columns);
    if (linear) ck_assert_int_eq(refactored, 0);
    if (linear) ck_assert_int_eq(by_columns, frames); /* O(N x patch) each */
    ck_assert_double_le(off_prescription(b, id, x0, d), 1e-12 * H);
    force_is_the_reactions(b, id, f, "liver2 drag");
    ck_assert_double_gt(f[0], 0.0); /* along the pull */
    ck_assert_int_eq(fbf_body_release_grab(b, id), FBF_OK);
    step_ok(b, 1, "the release");
    if (linear) ck_assert_int_eq(refactorizations(b), 0);
    x = test_positions(b);
    ck_assert_double_le(test_max_diff(x, x0, 3 * L->m.vertex_count), back_tolerance * H);
    free(x0), free(x);
}

/* Both falloffs, the rigid one on a copy of the settled body (it shares the factor). */
START_TEST(liver2_drag_linear)
{
    liver L;
    fbf_body *b, *copy = NULL;
    load_liver(&L);
    b = liver_body(&L, FBF_MODE_LINEAR, 1);
    ck_assert_int_eq(fbf_body_clone(b, &copy), FBF_OK);
    liver_drag(&L, b, 1, FBF_GRAB_SMOOTH, 200, 1e-10);
    liver_drag(&L, copy, 1, FBF_GRAB_RIGID, 200, 1e-10);
    fbf_body_destroy(copy);
    fbf_body_destroy(b);
    fbf_mesh_free(&L.m);
}
END_TEST

/* Measured back after the release (one increment): 6.6e-3 of the height smooth. */
START_TEST(liver2_drag_nonlinear)
{
    liver L;
    fbf_body *b;
    load_liver(&L);
    b = liver_body(&L, FBF_MODE_NONLINEAR, 1);
    liver_drag(&L, b, 0, FBF_GRAB_SMOOTH, 10, 0.02);
    fbf_body_destroy(b);
    fbf_mesh_free(&L.m);
}
END_TEST

/* The smooth falloff's limit (fiberfluid.h): its rim holds nearly still, so dragging its centre
 * past the rim turns the patch's own triangles over and the step refuses (measured on liver2 at
 * 17 % of the height, 1.2 radius; under 0.5.0's fold test 10.8 %), the body as it was; the
 * rigid patch of the same radius takes the drag to 20 %. */
START_TEST(smooth_patch_limit)
{
    liver L;
    fbf_body *smooth, *rigid = NULL;
    double *x0, d[3] = {0.0, 0.0, 0.0};
    int a = -1, r = -1, f;
    load_liver(&L);
    smooth = liver_body(&L, FBF_MODE_LINEAR, 0);
    ck_assert_int_eq(fbf_body_clone(smooth, &rigid), FBF_OK);
    x0 = test_positions(smooth);
    ck_assert_int_eq(fbf_body_grab(smooth, x0 + 3 * L.top, 2.0 * L.edge, &a), FBF_OK);
    ck_assert_int_eq(fbf_body_grab_ex(rigid, x0 + 3 * L.top, 2.0 * L.edge, FBF_GRAB_RIGID, &r),
                     FBF_OK);
    for (f = 1; f <= 20; f++) {
        fbf_status st;
        uint64_t before = fbf_body_get_state_hash(smooth);
        d[0] = 0.01 * f * (L.hi - L.lo);
        ck_assert_int_eq(fbf_body_move_grab(smooth, a, d), FBF_OK);
        ck_assert_int_eq(fbf_body_move_grab(rigid, r, d), FBF_OK);
        step_ok(rigid, 1, "the rigid patch");
        st = fbf_body_step(smooth, 1);
        if (f <= 10) {
            ck_assert_msg(st == FBF_OK, "smooth, %d %%: %s", f, fbf_body_get_last_error(smooth));
        } else if (st != FBF_OK) {
            ck_assert_int_eq(st, FBF_E_DIVERGED);
            ck_assert(fbf_body_get_state_hash(smooth) == before);
            break;
        }
    }
    ck_assert_msg(f >= 14 && f <= 20, "the smooth patch took %d %% of the height", f);
    free(x0);
    fbf_body_destroy(rigid);
    fbf_body_destroy(smooth);
    fbf_mesh_free(&L.m);
}
END_TEST

/* More than 48 axes (27 vertices) are rows: no factorization; more than 128 vertices (166)
 * are factored at the first frame like new fixes, and freed at the release like them (a
 * factorization); both hold their patch where prescribed. */
START_TEST(large_patches)
{
    liver L;
    fbf_body *b;
    double *x0, d[3];
    int id = -1, count;
    load_liver(&L);
    b = liver_body(&L, FBF_MODE_LINEAR, 0);
    x0 = test_positions(b);
    ck_assert_int_eq(fbf_body_grab(b, x0 + 3 * L.top, 3.0 * L.edge, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_get_grab_vertices(b, id, 0, NULL, NULL, &count), FBF_OK);
    ck_assert_int_gt(3 * count, 48);
    ck_assert_int_le(count, 128);
    ck_assert_int_eq(drag(b, &L, id, 0.09, 5, d, NULL), 0);
    ck_assert_double_le(off_prescription(b, id, x0, d), 1e-12 * (L.hi - L.lo));
    ck_assert_int_eq(fbf_body_release_grab(b, id), FBF_OK);
    step_ok(b, 1, "release");
    ck_assert_int_eq(refactorizations(b), 0);
    free(x0);
    x0 = test_positions(b);
    ck_assert_int_eq(fbf_body_grab_ex(b, x0 + 3 * L.top, 8.0 * L.edge, FBF_GRAB_RIGID, &id),
                     FBF_OK);
    ck_assert_int_eq(fbf_body_get_grab_vertices(b, id, 0, NULL, NULL, &count), FBF_OK);
    ck_assert_int_gt(count, 128);
    ck_assert_int_eq(drag(b, &L, id, 0.09, 5, d, NULL), 1); /* the first frame's */
    ck_assert_double_le(off_prescription(b, id, x0, d), 1e-12 * (L.hi - L.lo));
    ck_assert_int_eq(fbf_body_release_grab(b, id), FBF_OK);
    step_ok(b, 1, "release");
    ck_assert_int_eq(refactorizations(b), 1);
    free(x0);
    fbf_body_destroy(b);
    fbf_mesh_free(&L.m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * 2. What a grab is: its patch and weights, its force, its release, and the grab as state.
 */

/* The 642-vertex unit sphere (Y = gamma = 3), its cap (z >= 0.8) fixed, in mode, with a
 * progress callback (NULL: none). */
static fbf_body *sphere_calling(fbf_mesh *m, fbf_mode mode, fbf_volume volume,
                                int (*progress)(int, int, void *), void *user)
{
    fbf_body_def def;
    fbf_body *b = NULL;
    ck_assert_int_eq(fbf_mesh_icosphere(3, 1.0, NULL, m), FBF_OK);
    def = test_sphere_def(m, mode);
    def.volume = volume;
    def.progress = progress;
    def.progress_user = user;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, m, 0.8), FBF_OK);
    return b;
}

static fbf_body *sphere(fbf_mesh *m, fbf_mode mode, fbf_volume volume)
{
    return sphere_calling(m, mode, volume, NULL, NULL);
}

static const double EQUATOR[3] = {1.0, 0.0, 0.0}, ZERO[3] = {0.0, 0.0, 0.0};

/* The grab's first (lowest) vertex. */
static int grab_first(const fbf_body *b, int id)
{
    int v = -1, count;
    ck_assert_int_eq(fbf_body_get_grab_vertices(b, id, 1, &v, NULL, &count), FBF_OK);
    return v;
}

/* The patch: every vertex within the radius not already held, ascending, w = (1 - (r/R)^2)^2
 * (1 when rigid), fixed on every axis; a vertex the host fixes or another grab holds is left
 * out; fix, fix_many and set_displacement refuse a held vertex. */
START_TEST(patch_and_weights)
{
    const double R = 0.35;
    fbf_mesh m;
    fbf_body *b = sphere(&m, FBF_MODE_LINEAR, FBF_VOLUME_EXACT);
    double *w, *w2, second_point[3] = {0.9, 0.3, 0.0};
    int id = -1, id2 = -1, count, count2, *v, *v2, i, j = 0, k, host = -1;
    for (i = 0; i < m.vertex_count && host < 0; i++) { /* a vertex inside, fixed by the host */
        double r2 = 0.0;
        for (k = 0; k < 3; k++) r2 += pow(m.positions[3 * i + k] - EQUATOR[k], 2);
        if (sqrt(r2) > 0.5 * R && sqrt(r2) < R) host = i;
    }
    ck_assert_int_ge(host, 0);
    ck_assert_int_eq(fbf_body_fix(b, host, FBF_AXIS_Y), FBF_OK);
    ck_assert_int_eq(fbf_body_grab(b, EQUATOR, R, &id), FBF_OK);
    v = grab_vertices(b, id, &w, &count);
    for (i = 0; i < m.vertex_count; i++) {
        double r2 = 0.0;
        for (k = 0; k < 3; k++) r2 += pow(m.positions[3 * i + k] - EQUATOR[k], 2);
        if (!(sqrt(r2) < R) || i == host) { /* as the host left it: the cap, the one in y */
            const int cap = m.positions[3 * i + 2] >= 0.8 ? (int)FBF_AXIS_ALL : 0;
            ck_assert_int_eq(fbf_body_get_fixed_axes(b, i), i == host ? (int)FBF_AXIS_Y : cap);
            continue;
        }
        ck_assert_int_lt(j, count);
        ck_assert_int_eq(v[j], i);
        ck_assert_double_eq_tol(w[j], pow(1.0 - r2 / (R * R), 2), 1e-15);
        ck_assert_int_eq(fbf_body_get_fixed_axes(b, i), FBF_AXIS_ALL);
        j++;
    }
    ck_assert_int_eq(j, count);
    ck_assert_int_eq(fbf_body_fix(b, v[0], 0), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(fbf_body_get_last_error(b), "held by grab"));
    ck_assert_int_eq(fbf_body_fix_many(b, 1, v + count - 1, FBF_AXIS_X), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(fbf_body_get_last_error(b), "entry 0"));
    ck_assert_int_eq(fbf_body_set_displacement(b, v[0], ZERO), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_fixed_axes(b, v[0]), FBF_AXIS_ALL);
    /* an overlapping rigid grab takes the others, at weight 1 */
    ck_assert_int_eq(fbf_body_grab_ex(b, second_point, R, FBF_GRAB_RIGID, &id2), FBF_OK);
    ck_assert_int_ne(id2, id);
    v2 = grab_vertices(b, id2, &w2, &count2);
    for (i = 0; i < count2; i++) {
        for (k = 0; k < count; k++) ck_assert_int_ne(v2[i], v[k]);
        ck_assert_int_ne(v2[i], host);
        ck_assert_double_eq(w2[i], 1.0);
    }
    free(v), free(w), free(v2), free(w2);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Linear mode under the paper's volume row (a linear system; the exact volume adds its Newton's
 * second order): F(2d) = 2 F(d) to rounding, F = minus the reactions, along d; and the drag
 * holds the patch where prescribed. */
START_TEST(force_is_linear)
{
    const double d[3] = {0.0, 0.04, 0.02}, d2[3] = {0.0, 0.08, 0.04};
    fbf_mesh m;
    fbf_body *b = sphere(&m, FBF_MODE_LINEAR, FBF_VOLUME_PAPER), *twice = NULL;
    double f[3], f2[3], *x0;
    int id = -1, k;
    step_ok(b, 1, "factor");
    x0 = test_positions(b);
    ck_assert_int_eq(fbf_body_grab(b, EQUATOR, 0.4, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_clone(b, &twice), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(b, id, d), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(twice, id, d2), FBF_OK);
    step_ok(b, 1, "d");
    step_ok(twice, 1, "2d");
    ck_assert_int_eq(refactorizations(b) + refactorizations(twice), 0);
    force_is_the_reactions(b, id, f, "d");
    force_is_the_reactions(twice, id, f2, "2d");
    for (k = 0; k < 3; k++) ck_assert_double_eq_tol(f2[k], 2.0 * f[k], 1e-12 * fabs(f[1]));
    ck_assert_double_gt(f[1] * d[1] + f[2] * d[2], 0.0);
    ck_assert_double_le(off_prescription(b, id, x0, d), 1e-14);
    ck_assert_double_le(off_prescription(twice, id, x0, d2), 1e-14);
    free(x0);
    fbf_body_destroy(twice);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* The force follows the matrix: after a new modulus (linear mode factors again) the patch's
 * summed stiffness rows are made again, and the force is still minus the reactions. */
START_TEST(force_after_a_new_modulus)
{
    const double d[3] = {0.0, 0.05, 0.0}, d2[3] = {0.0, 0.1, 0.0}, young[3] = {6.0, 6.0, 6.0};
    fbf_mesh m;
    fbf_body *b = sphere(&m, FBF_MODE_LINEAR, FBF_VOLUME_EXACT);
    double f[3], f2[3];
    int id = -1;
    step_ok(b, 1, "factor");
    ck_assert_int_eq(fbf_body_grab(b, EQUATOR, 0.4, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(b, id, d), FBF_OK);
    step_ok(b, 1, "drag");
    force_is_the_reactions(b, id, f, "before");
    ck_assert_int_eq(fbf_body_set_young(b, young), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(b, id, d2), FBF_OK);
    step_ok(b, 1, "stiffer");
    ck_assert_int_eq(refactorizations(b), 1);
    force_is_the_reactions(b, id, f2, "after");
    ck_assert_double_gt(f2[1] - f[1], 1.1 * f[1]); /* the second half pulls a stiffer body */
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Without gravity the release brings the body back to rest: linear mode to rounding (no
 * factorization: the patch was rows), nonlinear mode near (the release in 4 increments). */
START_TEST(release_goes_back_to_rest)
{
    const double d[3] = {0.1, 0.05, -0.05};
    int mode;
    for (mode = 0; mode < 2; mode++) {
        fbf_mesh m;
        fbf_body *b = sphere(&m, mode ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR, FBF_VOLUME_EXACT);
        double *x, f[3];
        int id = -1;
        step_ok(b, 1, "factor");
        ck_assert_int_eq(fbf_body_grab(b, EQUATOR, 0.4, &id), FBF_OK);
        ck_assert_int_eq(fbf_body_move_grab(b, id, d), FBF_OK);
        step_ok(b, 2, "drag");
        ck_assert_int_eq(fbf_body_get_grab_force(b, id, f), FBF_OK);
        ck_assert_double_gt(f[0], 0.0);
        ck_assert_int_eq(fbf_body_release_grab(b, id), FBF_OK);
        ck_assert_int_eq(fbf_body_get_grab_force(b, id, f), FBF_E_INVALID_ARGUMENT);
        ck_assert_int_eq(fbf_body_get_fixed_axes(b, 0), 0);
        step_ok(b, 4, "release");
        if (!mode) ck_assert_int_eq(refactorizations(b), 0);
        x = test_positions(b);
        ck_assert_double_le(test_max_diff(x, m.positions, 3 * m.vertex_count),
                            mode ? 2e-3 : 1e-12);
        free(x);
        fbf_body_destroy(b);
        fbf_mesh_free(&m);
    }
}
END_TEST

/* A copy takes the grabs (ids, patch, prescription): the same state hash and force, and it
 * steps bit for bit as the original (linear mode shares the factor); releasing it on the copy
 * leaves the original's. A reset keeps the grab, its patch at rest (not where gravity had it at
 * the grab); a move then counts from rest. */
START_TEST(clone_and_reset)
{
    const double d[3] = {0.0, 0.1, 0.0}, g[3] = {0.0, 0.0, -1.0};
    fbf_mesh m;
    fbf_body *b = sphere(&m, FBF_MODE_LINEAR, FBF_VOLUME_EXACT), *copy = NULL;
    double fa[3], fb[3], *xa, *xb;
    int id = -1, count;
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    step_ok(b, 1, "sag");
    ck_assert_int_eq(fbf_body_grab(b, EQUATOR, 0.4, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(b, id, d), FBF_OK);
    step_ok(b, 1, "drag");
    ck_assert_int_eq(fbf_body_clone(b, &copy), FBF_OK);
    ck_assert(fbf_body_get_state_hash(copy) == fbf_body_get_state_hash(b));
    ck_assert_int_eq(fbf_body_get_grab_force(b, id, fa), FBF_OK);
    ck_assert_int_eq(fbf_body_get_grab_force(copy, id, fb), FBF_OK);
    ck_assert(memcmp(fa, fb, sizeof fa) == 0);
    ck_assert_int_eq(fbf_body_move_grab(b, id, EQUATOR), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(copy, id, EQUATOR), FBF_OK);
    step_ok(b, 1, "original");
    step_ok(copy, 1, "copy");
    xa = test_positions(b), xb = test_positions(copy);
    ck_assert(memcmp(xa, xb, 3 * (size_t)m.vertex_count * sizeof *xa) == 0);
    free(xa), free(xb);
    ck_assert_int_eq(fbf_body_release_grab(copy, id), FBF_OK);
    ck_assert_int_eq(fbf_body_get_grab_vertices(b, id, 0, NULL, NULL, &count), FBF_OK);
    ck_assert_int_gt(count, 0);
    ck_assert_int_eq(fbf_body_reset(b), FBF_OK);
    ck_assert_int_eq(fbf_body_get_grab_vertices(b, id, 0, NULL, NULL, &count), FBF_OK);
    ck_assert_int_gt(count, 0);
    ck_assert_int_eq(fbf_body_get_fixed_axes(b, grab_first(b, id)), FBF_AXIS_ALL);
    step_ok(b, 1, "after the reset"); /* nothing moves: the patch is held at rest */
    ck_assert_double_le(off_prescription(b, id, m.positions, ZERO), 1e-15);
    ck_assert_int_eq(fbf_body_move_grab(b, id, d), FBF_OK);
    step_ok(b, 1, "a move from rest");
    ck_assert_double_le(off_prescription(b, id, m.positions, d), 1e-14);
    fbf_body_destroy(copy);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

static int cancel_when(int done, int total, void *user)
{
    (void)done, (void)total;
    return *(const int *)user;
}

/* A cancelled step leaves the grab as it was (the state hash, its force), and the body then
 * steps bit for bit as a copy that never tried it. */
START_TEST(failed_step_keeps_the_grab)
{
    const double d[3] = {0.05, 0.05, 0.0};
    fbf_mesh m;
    fbf_body *b, *twin = NULL;
    double f[3], f_after[3], f_twin[3], *xa, *xb;
    uint64_t hash;
    int id = -1, cancelling = 0;
    b = sphere_calling(&m, FBF_MODE_LINEAR, FBF_VOLUME_EXACT, cancel_when, &cancelling);
    step_ok(b, 1, "factor");
    ck_assert_int_eq(fbf_body_grab(b, EQUATOR, 0.4, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(b, id, d), FBF_OK);
    step_ok(b, 1, "drag");
    ck_assert_int_eq(fbf_body_clone(b, &twin), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(b, id, EQUATOR), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(twin, id, EQUATOR), FBF_OK);
    hash = fbf_body_get_state_hash(b);
    ck_assert_int_eq(fbf_body_get_grab_force(b, id, f), FBF_OK);
    cancelling = 1;
    ck_assert_int_eq(fbf_body_step(b, 2), FBF_E_CANCELLED);
    cancelling = 0;
    ck_assert(fbf_body_get_state_hash(b) == hash);
    ck_assert_int_eq(fbf_body_get_grab_force(b, id, f_after), FBF_OK);
    ck_assert(memcmp(f, f_after, sizeof f) == 0);
    step_ok(b, 2, "after the cancelled step");
    step_ok(twin, 2, "the twin");
    xa = test_positions(b), xb = test_positions(twin);
    ck_assert(memcmp(xa, xb, 3 * (size_t)m.vertex_count * sizeof *xa) == 0);
    ck_assert_int_eq(fbf_body_get_grab_force(b, id, f_after), FBF_OK);
    ck_assert_int_eq(fbf_body_get_grab_force(twin, id, f_twin), FBF_OK);
    ck_assert(memcmp(f_twin, f_after, sizeof f) == 0);
    free(xa), free(xb);
    fbf_body_destroy(twin);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* With a tool (a plane the sphere rests on, its cap free: the plane and the grab hold it) in
 * both modes: the frames succeed, the patch is where prescribed and its force is minus its
 * reactions; the release then lets it go. */
START_TEST(grab_with_a_tool)
{
    int mode;
    for (mode = 0; mode < 2; mode++) {
        fbf_mesh m;
        fbf_body_def def;
        fbf_tool_def plane = fbf_default_tool_def();
        fbf_body *b = NULL;
        const double top[3] = {0.0, 0.0, 1.0}, g[3] = {0.0, 0.0, -1.0};
        double d[3] = {0.0, 0.0, 0.0}, f[3], *x0;
        int tool = -1, id = -1, k;
        ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
        def = test_sphere_def(&m, mode ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR);
        ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
        plane.position[2] = -1.0;
        ck_assert_int_eq(fbf_body_add_tool(b, &plane, &tool), FBF_OK);
        x0 = test_positions(b);
        ck_assert_int_eq(fbf_body_grab_ex(b, top, 0.5, FBF_GRAB_RIGID, &id), FBF_OK);
        ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
        for (k = 1; k <= 3; k++) {
            d[0] = 0.03 * k, d[2] = -0.02 * k;
            ck_assert_int_eq(fbf_body_move_grab(b, id, d), FBF_OK);
            step_ok(b, 1, "a frame with a tool");
        }
        ck_assert_double_le(off_prescription(b, id, x0, d), 1e-12);
        force_is_the_reactions(b, id, f, "with a tool");
        ck_assert_int_eq(fbf_body_release_grab(b, id), FBF_OK);
        ck_assert_int_eq(fbf_body_remove_tool(b, tool), FBF_OK);
        free(x0);
        fbf_body_destroy(b);
        fbf_mesh_free(&m);
    }
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * 3. Refusals: a status, a message and no change (the state hash, the grab's patch).
 */

static void refused(fbf_body *b, fbf_status got, fbf_status want, uint64_t hash,
                    const char *what)
{
    ck_assert_msg(got == want, "%s: %s, not %s", what, fbf_status_string(got),
                  fbf_status_string(want));
    ck_assert_msg(fbf_body_get_last_error(b)[0] != '\0', "%s: no message", what);
    ck_assert_msg(fbf_body_get_state_hash(b) == hash, "%s: the state changed", what);
}

START_TEST(bad_input_refused)
{
    const double nan3[3] = {NAN, 0.0, 0.0}, inf3[3] = {0.0, INFINITY, 0.0},
                 far[3] = {5.0, 0.0, 0.0}, cap[3] = {0.0, 0.0, 1.0}, d[3] = {0.1, 0.0, 0.0};
    fbf_mesh m;
    fbf_body *b = sphere(&m, FBF_MODE_LINEAR, FBF_VOLUME_EXACT);
    double f[3];
    int id = -1, other = -1, count, v;
    uint64_t hash;
    const char *error;
    step_ok(b, 1, "factor");
    ck_assert_int_eq(fbf_body_grab(b, EQUATOR, 0.4, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(b, id, d), FBF_OK);
    step_ok(b, 1, "drag"); /* displaced: a new grab's fix would change the hash */
    hash = fbf_body_get_state_hash(b);
    ck_assert_int_eq(fbf_body_grab(NULL, EQUATOR, 0.4, &other), FBF_E_INVALID_ARGUMENT);
    refused(b, fbf_body_grab(b, NULL, 0.4, &other), FBF_E_INVALID_ARGUMENT, hash, "NULL point");
    refused(b, fbf_body_grab(b, far, 0.4, NULL), FBF_E_INVALID_ARGUMENT, hash, "NULL id");
    refused(b, fbf_body_grab(b, nan3, 0.4, &other), FBF_E_NOT_FINITE, hash, "NaN point");
    refused(b, fbf_body_grab(b, inf3, 0.4, &other), FBF_E_NOT_FINITE, hash, "inf point");
    refused(b, fbf_body_grab(b, far, NAN, &other), FBF_E_NOT_FINITE, hash, "NaN radius");
    refused(b, fbf_body_grab(b, far, INFINITY, &other), FBF_E_NOT_FINITE, hash, "inf radius");
    refused(b, fbf_body_grab(b, far, -1.0, &other), FBF_E_INVALID_ARGUMENT, hash, "radius < 0");
    refused(b, fbf_body_grab(b, far, 0.0, &other), FBF_E_INVALID_ARGUMENT, hash, "radius 0");
    refused(b, fbf_body_grab_ex(b, far, 5.0, (fbf_grab_falloff)7, &other),
            FBF_E_INVALID_ARGUMENT, hash, "falloff 7");
    refused(b, fbf_body_grab(b, far, 0.4, &other), FBF_E_INVALID_ARGUMENT, hash, "no vertex");
    error = fbf_body_get_last_error(b);
    ck_assert_msg(strstr(error, "no vertex within radius") && strstr(error, "nearest"), "%s",
                  error);
    refused(b, fbf_body_grab(b, cap, 0.1, &other), FBF_E_INVALID_ARGUMENT, hash, "all fixed");
    ck_assert_ptr_nonnull(strstr(fbf_body_get_last_error(b), "fixed or held"));
    refused(b, fbf_body_grab(b, EQUATOR, 0.01, &other), FBF_E_INVALID_ARGUMENT, hash,
            "all grabbed");
    ck_assert_int_eq(other, -1);
    refused(b, fbf_body_move_grab(b, id + 1, d), FBF_E_INVALID_ARGUMENT, hash, "move: bad id");
    refused(b, fbf_body_move_grab(b, -1, d), FBF_E_INVALID_ARGUMENT, hash, "move: id -1");
    refused(b, fbf_body_move_grab(b, id, NULL), FBF_E_INVALID_ARGUMENT, hash, "move: NULL");
    refused(b, fbf_body_move_grab(b, id, nan3), FBF_E_NOT_FINITE, hash, "move: NaN");
    refused(b, fbf_body_release_grab(b, 99), FBF_E_INVALID_ARGUMENT, hash, "release: bad id");
    refused(b, fbf_body_get_grab_force(b, 99, f), FBF_E_INVALID_ARGUMENT, hash, "force: id");
    refused(b, fbf_body_get_grab_force(b, id, NULL), FBF_E_INVALID_ARGUMENT, hash,
            "force: NULL");
    refused(b, fbf_body_get_grab_vertices(b, 99, 1, &v, NULL, &count), FBF_E_INVALID_ARGUMENT,
            hash, "vertices: id");
    refused(b, fbf_body_get_grab_vertices(b, id, 1, &v, NULL, NULL), FBF_E_INVALID_ARGUMENT,
            hash, "vertices: NULL count");
    refused(b, fbf_body_get_grab_vertices(b, id, -1, &v, NULL, &count), FBF_E_INVALID_ARGUMENT,
            hash, "vertices: capacity -1");
    ck_assert_int_eq(fbf_body_move_grab(NULL, id, d), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_release_grab(NULL, id), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_grab_force(NULL, id, f), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_grab_vertices(NULL, id, 0, NULL, NULL, &count),
                     FBF_E_INVALID_ARGUMENT);
    /* a released id is no longer one */
    ck_assert_int_eq(fbf_body_release_grab(b, id), FBF_OK);
    hash = fbf_body_get_state_hash(b);
    refused(b, fbf_body_release_grab(b, id), FBF_E_INVALID_ARGUMENT, hash, "released twice");
    refused(b, fbf_body_move_grab(b, id, d), FBF_E_INVALID_ARGUMENT, hash, "move: released");
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* The grab's calls from inside the body's progress callback are refused and change nothing;
 * fbf_body_get_grab_vertices, a read-out, is allowed. */
typedef struct callback_calls {
    fbf_body *b;
    int id, calls;
    fbf_status grab, move, release, force;
    int vertices_ok;
} callback_calls;

static int call_back(int done, int total, void *user)
{
    callback_calls *c = user;
    double f[3];
    int other, count;
    (void)done, (void)total;
    if (!c->b) return 0;
    c->calls++;
    c->grab = fbf_body_grab(c->b, EQUATOR, 0.6, &other);
    c->move = fbf_body_move_grab(c->b, c->id, EQUATOR);
    c->release = fbf_body_release_grab(c->b, c->id);
    c->force = fbf_body_get_grab_force(c->b, c->id, f);
    c->vertices_ok = fbf_body_get_grab_vertices(c->b, c->id, 0, NULL, NULL, &count) == FBF_OK;
    return 0;
}

START_TEST(callbacks_cannot_grab)
{
    const double d[3] = {0.0, 0.05, 0.0};
    fbf_mesh m;
    fbf_body *b, *twin = NULL;
    callback_calls c;
    double *xa, *xb;
    memset(&c, 0, sizeof c);
    b = sphere_calling(&m, FBF_MODE_LINEAR, FBF_VOLUME_EXACT, call_back, &c);
    ck_assert_int_eq(fbf_body_grab(b, EQUATOR, 0.4, &c.id), FBF_OK);
    ck_assert_int_eq(fbf_body_move_grab(b, c.id, d), FBF_OK);
    ck_assert_int_eq(fbf_body_clone(b, &twin), FBF_OK); /* its callback does nothing */
    c.b = b;
    step_ok(b, 2, "a step whose callback calls back");
    c.b = NULL;
    step_ok(twin, 2, "the twin");
    ck_assert_int_eq(c.calls, 2);
    ck_assert_int_eq(c.grab, FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(c.move, FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(c.release, FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(c.force, FBF_E_INVALID_ARGUMENT);
    ck_assert(c.vertices_ok);
    xa = test_positions(b), xb = test_positions(twin);
    ck_assert(memcmp(xa, xb, 3 * (size_t)m.vertex_count * sizeof *xa) == 0);
    free(xa), free(xb);
    fbf_body_destroy(twin);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * 4. Every allocation of a grab's life may fail: the call gives FBF_E_NOMEM, changes nothing
 * (a failed first grab leaves the body as one that never grabbed) and nothing leaks.
 */

static fbf_status grab_life(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    const fbf_mesh *m = ctx;
    const double d[3] = {0.0, 0.05, 0.0}, side[3] = {0.0, 1.0, 0.0};
    fbf_body_def def = test_sphere_def(m, FBF_MODE_LINEAR);
    fbf_body *b = NULL, *copy = NULL;
    double f[3];
    int id = -1, id2 = -1, k;
    uint64_t hash;
    fbf_status st;
    (void)state;
    def.allocator = a;
    if ((st = fbf_body_create(&def, &b)) != FBF_OK) return st;
    if ((st = test_fix_z_at_least(b, m, 0.8)) != FBF_OK || (st = fbf_body_step(b, 1)) != FBF_OK)
        goto done;
    hash = fbf_body_get_state_hash(b);
    if ((st = fbf_body_grab(b, EQUATOR, 0.5, &id)) != FBF_OK) {
        ck_assert(fbf_body_get_state_hash(b) == hash);
        ck_assert_int_eq(fbf_body_get_grab_vertices(b, 0, 0, NULL, NULL, &k),
                         FBF_E_INVALID_ARGUMENT);
        goto done;
    }
    if ((st = fbf_body_move_grab(b, id, d)) != FBF_OK || (st = fbf_body_step(b, 1)) != FBF_OK ||
        (st = fbf_body_get_grab_force(b, id, f)) != FBF_OK)
        goto done;
    for (k = 0; k < 5 && st == FBF_OK; k++) /* more slots than the first room holds */
        st = fbf_body_grab(b, side, 0.3 + 0.05 * k, &id2);
    if (st == FBF_E_INVALID_ARGUMENT) st = FBF_OK; /* the side's vertices all taken */
    if (st != FBF_OK || (st = fbf_body_clone(b, &copy)) != FBF_OK ||
        (st = fbf_body_step(copy, 1)) != FBF_OK ||
        (st = fbf_body_get_grab_force(copy, id, f)) != FBF_OK ||
        (st = fbf_body_release_grab(b, id)) != FBF_OK || (st = fbf_body_step(b, 1)) != FBF_OK)
        goto done;
done:
    fbf_body_destroy(copy);
    fbf_body_destroy(b);
    return st;
}

START_TEST(allocations)
{
    fbf_mesh m;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_gt(for_each_failing_allocation(grab_life, &m, 2000), 20);
    fbf_mesh_free(&m);
}
END_TEST


/* Linear mode's plan for a grab's frames: the rows of the grab are made once (W, its factor
 * and the volume direction, kept while the rows and the factor stay) and each frame is a
 * combination of the response columns (only rows move); a host's moving factored fix still
 * goes by a solve. */
START_TEST(grab_frames_plan)
{
    fbf_mesh m;
    fbf_body *b = sphere(&m, FBF_MODE_LINEAR, FBF_VOLUME_EXACT);
    double d[3] = {0.0, 0.0, 0.0}, held[3];
    int id = -1, k, cap = 0;
    step_ok(b, 1, "factor");
    ck_assert_int_eq(fbf_body_grab(b, EQUATOR, 0.4, &id), FBF_OK);
    for (k = 1; k <= 4; k++) {
        d[1] = 0.02 * k;
        ck_assert_int_eq(fbf_body_move_grab(b, id, d), FBF_OK);
        step_ok(b, 1, "a frame");
        ck_assert_int_eq(refactorizations(b), 0);
        ck_assert_int_ge(column_solves(b), 1);
        ck_assert_int_eq(b->constraints.builds, 1);
    }
    while (m.positions[3 * cap + 2] < 0.8) cap++; /* a factored fix, moved */
    held[0] = 0.0, held[1] = 0.01, held[2] = 0.0; /* from rest (it is at rest) */
    ck_assert_int_eq(fbf_body_set_displacement(b, cap, held), FBF_OK);
    step_ok(b, 1, "a moving factored fix");
    ck_assert_int_eq(column_solves(b), 0);
    ck_assert_int_eq(b->constraints.builds, 1);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

Suite *grab_suite(void)
{
    Suite *s = suite_create("grab");
    TCase *t = tcase_create("liver2");
    tcase_set_timeout(t, 300); /* seconds here; minutes under the sanitizers */
    tcase_add_test(t, liver2_drag_linear);
    tcase_add_test(t, liver2_drag_nonlinear);
    tcase_add_test(t, smooth_patch_limit);
    tcase_add_test(t, large_patches);
    suite_add_tcase(s, t);
    t = tcase_create("semantics");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, patch_and_weights);
    tcase_add_test(t, force_is_linear);
    tcase_add_test(t, release_goes_back_to_rest);
    tcase_add_test(t, clone_and_reset);
    tcase_add_test(t, force_after_a_new_modulus);
    tcase_add_test(t, failed_step_keeps_the_grab);
    tcase_add_test(t, grab_with_a_tool);
    tcase_add_test(t, grab_frames_plan);
    suite_add_tcase(s, t);
    t = tcase_create("refusals");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, bad_input_refused);
    tcase_add_test(t, callbacks_cannot_grab);
    tcase_add_test(t, allocations);
    suite_add_tcase(s, t);
    return s;
}
