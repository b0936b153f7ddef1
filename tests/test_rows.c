/* The second wave's own units on small hand-made inputs: the rows' small dense solvers
 * (src/dense_small.h), the state's field table (src/state.h) and the planner's decisions
 * (src/body_step.c, read through the step's stats). */
#include "helpers.h"
#include "suites.h"

#include "common.h"
#include "dense_small.h"
#include "state.h"

#include <check.h>
#include <math.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * Small dense solvers: matrices whose factors and solutions are exact in binary.
 */

/* M = L L^T for L = [2 0 0; 1 3 0; 2 1 4]. */
static const double M3[9] = {4, 2, 4, 2, 10, 5, 4, 5, 21};
static const double L3[9] = {2, 0, 0, 1, 3, 0, 2, 1, 4};

START_TEST(spd_factor_by_hand)
{
    double L[9] = {0}, inplace[9], x[3];
    const double b[3] = {4 * 1 + 2 * 2 + 4 * 3, 2 * 1 + 10 * 2 + 5 * 3, 4 * 1 + 5 * 2 + 21 * 3};
    int i, j;
    ck_assert(fbf__spd_factor(M3, 3, L, 0.0));
    for (i = 0; i < 3; i++)
        for (j = 0; j <= i; j++) ck_assert_double_eq(L[i * 3 + j], L3[i * 3 + j]);
    memcpy(inplace, M3, sizeof inplace); /* in place: the lower triangle becomes L */
    ck_assert(fbf__spd_factor(inplace, 3, inplace, 0.0));
    for (i = 0; i < 3; i++)
        for (j = 0; j <= i; j++) ck_assert_double_eq(inplace[i * 3 + j], L3[i * 3 + j]);
    fbf__spd_solve(L, 3, b, x);
    ck_assert_double_eq(x[0], 1.0);
    ck_assert_double_eq(x[1], 2.0);
    ck_assert_double_eq(x[2], 3.0);
    memcpy(x, b, sizeof x); /* x may be r */
    fbf__spd_solve(L, 3, x, x);
    ck_assert_double_eq(x[2], 3.0);
}
END_TEST

START_TEST(spd_factor_refuses_by_its_floor)
{
    const double semidefinite[4] = {1, 1, 1, 1};
    const double tiny[4] = {1, 0, 0, 1e-13}; /* positive, but 1e-13 of the scale */
    double L[4];
    ck_assert(!fbf__spd_factor(semidefinite, 2, L, 0.0));
    ck_assert(fbf__spd_factor(tiny, 2, L, 0.0)); /* the constraints' floor: positive */
    ck_assert(!fbf__spd_factor(tiny, 2, L, 1e-12)); /* the contact's: 1e-12 of the scale */
}
END_TEST

START_TEST(dense_solve_pivots_by_hand)
{
    /* a zero first pivot: row exchange; solution (1, -1, 2) */
    double A[9] = {0, 1, 1, 2, 0, 1, 1, 1, 0}, b[3] = {-1 + 2, 2 + 2, 1 - 1};
    double S[4] = {1, 2, 2, 4}, c[2] = {1, 2};
    ck_assert(fbf__dense_solve(A, 3, b));
    ck_assert_double_eq(b[0], 1.0);
    ck_assert_double_eq(b[1], -1.0);
    ck_assert_double_eq(b[2], 2.0);
    ck_assert(!fbf__dense_solve(S, 2, c)); /* singular */
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The state's table on a hand-made two-vertex state.
 */

enum { N2 = 2 };

typedef struct hand_state {
    fbf__state s;
    double shape[3][N2 + 1], force_t[3 * N2], force_a[3 * N2], shift_t[3 * N2], shift_a[3 * N2];
    double contact[3 * N2], stick[3 * N2], reaction[3 * N2], loads[3 * N2], base[3 * N2];
    int contact_tool[N2], stick_tool[N2];
    fbf__tool_state tool[2];
    fbf__grab grab[2];
    int grab_of[N2], grab_next[N2];
    double grab_weight[N2], grab_base[3 * N2];
} hand_state;

static void make_state(hand_state *h, double seed)
{
    double *const arrays[] = {h->force_t, h->force_a, h->shift_t, h->shift_a, h->contact,
                              h->stick,   h->reaction, h->loads,  h->base};
    int k, i, d;
    memset(h, 0, sizeof *h);
    h->s.N = N2;
    for (d = 0; d < 3; d++) {
        h->s.shape[d] = h->shape[d];
        for (i = 1; i <= N2; i++) h->shape[d][i] = seed + d + 0.25 * i;
    }
    for (k = 0; k < 9; k++)
        for (i = 0; i < 3 * N2; i++) arrays[k][i] = seed * (k + 1) + i;
    h->s.force.target = h->force_t, h->s.force.applied = h->force_a;
    h->s.shift.target = h->shift_t, h->s.shift.applied = h->shift_a;
    h->s.forces_set = h->s.shifts_set = 1;
    h->s.contact_force = h->contact, h->s.stick_point = h->stick;
    h->s.contact_tool = h->contact_tool, h->s.stick_tool = h->stick_tool;
    h->contact_tool[0] = 1, h->stick_tool[1] = 0;
    h->s.tool = h->tool, h->s.tool_slots = 2, h->s.tool_capacity = 2;
    h->tool[1].pos[0] = seed, h->tool[1].contact.area = seed;
    h->s.reaction = h->reaction, h->s.reaction_loads = h->loads, h->s.reaction_base = h->base;
    h->s.pressure = seed;
    h->s.accel.applied[2] = -seed, h->s.accel.target[2] = -2 * seed;
    h->s.volume.applied = 1 + seed, h->s.volume.target = 2 + seed;
    h->s.density.applied = seed, h->s.density.target = 3 * seed;
    /* grab 1 holds vertex 1 (slot 0 free) */
    h->s.grab = h->grab, h->s.grab_slots = 2, h->s.grab_capacity = 2;
    h->grab[0].first = -1, h->grab[1].first = 1, h->grab[1].count = 1, h->grab[1].radius = seed;
    h->s.grab_of = h->grab_of, h->s.grab_next = h->grab_next;
    h->s.grab_weight = h->grab_weight, h->s.grab_base = h->grab_base;
    h->grab_of[0] = h->grab_next[0] = h->grab_next[1] = -1, h->grab_of[1] = 1;
    h->grab_weight[1] = 0.5;
    for (i = 0; i < 3 * N2; i++) h->grab_base[i] = i >= 3 ? seed * i : 0.0;
}

START_TEST(state_save_restore_by_hand)
{
    static hand_state live, before;
    fbf__state snapshot;
    const fbf_allocator a = fbf__allocator_or_default(NULL);
    uint64_t hash;
    memset(&snapshot, 0, sizeof snapshot);
    make_state(&live, 1.5);
    make_state(&before, 1.5);
    hash = fbf__state_hash(&live.s);
    ck_assert_int_eq(fbf__state_reserve_like(&snapshot, &live.s, &a), FBF_OK);
    fbf__state_save(&snapshot, &live.s);
    live.shape[2][2] = 9.0, live.force_a[5] = 9.0, live.contact[1] = 9.0;
    live.s.pressure = 9.0, live.tool[1].pos[0] = 9.0, live.contact_tool[0] = -1;
    live.loads[3] = 9.0, live.s.volume.applied = 9.0;
    ck_assert(fbf__state_hash(&live.s) != hash);
    fbf__state_restore(&live.s, &snapshot);
    ck_assert(fbf__state_hash(&live.s) == hash);
    ck_assert(memcmp(live.shape, before.shape, sizeof live.shape) == 0);
    ck_assert(memcmp(live.force_a, before.force_a, sizeof live.force_a) == 0);
    ck_assert(memcmp(live.contact, before.contact, sizeof live.contact) == 0);
    ck_assert(memcmp(live.tool, before.tool, sizeof live.tool) == 0);
    ck_assert(memcmp(live.loads, before.loads, sizeof live.loads) == 0);
    ck_assert_int_eq(live.contact_tool[0], 1);
    ck_assert_double_eq(live.s.pressure, 1.5);
    ck_assert_double_eq(live.s.volume.applied, 2.5);
    /* a step never changes a target, nor (linear mode) the reactions: they are not saved */
    live.force_t[0] = 7.0, live.reaction[0] = 7.0;
    fbf__state_restore(&live.s, &snapshot);
    ck_assert_double_eq(live.force_t[0], 7.0);
    ck_assert_double_eq(live.reaction[0], 7.0);
    /* forces never set: their applied values are not saved either */
    live.s.forces_set = 0;
    fbf__state_save(&snapshot, &live.s);
    live.force_a[0] = 7.0;
    fbf__state_restore(&live.s, &snapshot);
    ck_assert_double_eq(live.force_a[0], 7.0);
    fbf__state_free(&snapshot, &a);
}
END_TEST

START_TEST(state_hash_copy_reset_by_hand)
{
    static hand_state one, two;
    make_state(&one, 1.5);
    make_state(&two, 2.5);
    ck_assert(fbf__state_hash(&one.s) != fbf__state_hash(&two.s));
    one.force_t[0] = 100.0; /* a target is not the state's identity */
    one.s.density.target = 100.0;
    make_state(&two, 1.5);
    ck_assert(fbf__state_hash(&one.s) == fbf__state_hash(&two.s));
    one.shift_a[5] = 100.0; /* an applied load is */
    ck_assert(fbf__state_hash(&one.s) != fbf__state_hash(&two.s));
    make_state(&one, 1.5);
    make_state(&two, 2.5);
    two.s.tool = NULL, two.s.tool_slots = 0; /* a copy has no tools */
    fbf__state_copy(&two.s, &one.s);
    ck_assert(fbf__state_hash(&one.s) == fbf__state_hash(&two.s));
    ck_assert(memcmp(one.force_t, two.force_t, sizeof one.force_t) == 0); /* targets too */
    ck_assert_double_eq(two.s.volume.target, one.s.volume.target);
    fbf__state_reset(&one.s);
    ck_assert_double_eq(one.force_a[3], 0.0);
    ck_assert_double_eq(one.force_t[3], 0.0);
    ck_assert_double_eq(one.reaction[3], 0.0);
    ck_assert_double_eq(one.s.pressure, 0.0);
    ck_assert_int_eq(one.contact_tool[0], -1);
    ck_assert_int_eq(one.stick_tool[1], -1);
    ck_assert_double_eq(one.shape[0][1], 1.75);  /* the shape is the caller's */
    ck_assert_double_eq(one.tool[1].pos[0], 1.5); /* the tools' poses stay */
    ck_assert_double_eq(one.grab_base[4], 0.0);   /* the grabs stay, their patch at rest */
    ck_assert_int_eq(one.grab_of[1], 1);
    ck_assert_double_eq(one.grab_weight[1], 0.5);
    ck_assert_double_eq(one.grab[1].radius, 1.5);
}
END_TEST

/* The grabs are the state's identity (a boundary condition the host set) and a copy's. */
START_TEST(state_grabs_by_hand)
{
    static hand_state one, two;
    make_state(&one, 1.5);
    make_state(&two, 1.5);
    ck_assert(fbf__state_hash(&one.s) == fbf__state_hash(&two.s));
    two.grab_weight[1] = 0.25;
    ck_assert(fbf__state_hash(&one.s) != fbf__state_hash(&two.s));
    make_state(&two, 1.5);
    two.grab_of[0] = 1, two.grab_next[1] = 0;
    ck_assert(fbf__state_hash(&one.s) != fbf__state_hash(&two.s));
    make_state(&two, 1.5);
    two.grab[1].radius = 2.0;
    ck_assert(fbf__state_hash(&one.s) != fbf__state_hash(&two.s));
    make_state(&two, 1.5);
    two.s.grab = NULL, two.s.grab_of = two.s.grab_next = NULL; /* a body that never grabbed */
    two.s.grab_weight = two.s.grab_base = NULL, two.s.grab_slots = 0;
    ck_assert(fbf__state_hash(&one.s) != fbf__state_hash(&two.s));
    make_state(&two, 2.5);
    two.grab_weight[1] = 0.0, two.grab[1].radius = 0.0, two.s.grab_slots = 1;
    two.s.tool = NULL, two.s.tool_slots = 0;
    fbf__state_copy(&two.s, &one.s);
    ck_assert_int_eq(two.s.grab_slots, 2);
    ck_assert_double_eq(two.grab_weight[1], 0.5);
    ck_assert_double_eq(two.grab[1].radius, 1.5);
    ck_assert_double_eq(two.grab_base[4], one.grab_base[4]);
    ck_assert(fbf__state_hash(&one.s) == fbf__state_hash(&two.s));
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The planner's decisions, as the stats of the step show them.
 */

typedef struct planned {
    fbf_mesh m;
    fbf_body *b;
} planned;

static void plan_body(planned *w, fbf_mode mode, fbf_solver solver, void (*edit)(fbf_body_def *))
{
    fbf_body_def def;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &w->m), FBF_OK);
    def = test_sphere_def(&w->m, mode);
    def.solver = solver;
    if (edit) edit(&def);
    ck_assert_int_eq(fbf_body_create(&def, &w->b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(w->b, &w->m, 0.8), FBF_OK);
}

static fbf_step_stats step_stats(fbf_body *b, int increments)
{
    fbf_step_stats s;
    ck_assert_int_eq(fbf_body_step(b, increments), FBF_OK);
    ck_assert_int_eq(fbf_body_get_stats(b, &s), FBF_OK);
    return s;
}

static void pull(fbf_body *b, int v, double z)
{
    const double f[3] = {0.0, 0.0, z};
    ck_assert_int_eq(fbf_body_set_force(b, v, f), FBF_OK);
}

static void done(planned *w)
{
    fbf_body_destroy(w->b);
    fbf_mesh_free(&w->m);
}

START_TEST(plan_drag_frame_by_columns_unless_a_tool)
{
    planned w;
    fbf_tool_def plane = fbf_default_tool_def();
    int id;
    plan_body(&w, FBF_MODE_LINEAR, FBF_SOLVER_BLOCK, NULL);
    pull(w.b, 100, -0.05);
    (void)step_stats(w.b, 1); /* factors */
    pull(w.b, 100, -0.1);
    ck_assert_int_gt(step_stats(w.b, 1).column_solves, 0);
    plane.position[2] = -5.0; /* far below: never touches */
    ck_assert_int_eq(fbf_body_add_tool(w.b, &plane, &id), FBF_OK);
    pull(w.b, 100, -0.15);
    ck_assert_int_eq(step_stats(w.b, 1).column_solves, 0);
    done(&w);
}
END_TEST

static void no_cache(fbf_body_def *def) { def->column_cache_bytes = 1; }

START_TEST(plan_no_columns_without_room)
{
    planned w;
    plan_body(&w, FBF_MODE_LINEAR, FBF_SOLVER_BLOCK, no_cache);
    pull(w.b, 100, -0.05);
    (void)step_stats(w.b, 1);
    pull(w.b, 100, -0.1);
    ck_assert_int_eq(step_stats(w.b, 1).column_solves, 0);
    done(&w);
}
END_TEST

START_TEST(plan_nonlinear_iterates_where_the_solver_preconditions)
{
    const fbf_solver solver = _i == 0 ? FBF_SOLVER_BLOCK : FBF_SOLVER_SPARSE;
    planned w;
    fbf_step_stats s;
    if (!test_solver_or_skip(solver)) return;
    plan_body(&w, FBF_MODE_NONLINEAR, solver, NULL);
    pull(w.b, 100, -0.05);
    s = step_stats(w.b, 2);
    pull(w.b, 100, -0.1);
    s = step_stats(w.b, 2);
    if (solver == FBF_SOLVER_BLOCK) { /* CG on the factor in hand */
        ck_assert_int_eq(s.refactorizations, 0);
        ck_assert_int_gt(s.krylov_iterations, 0);
    } else { /* every solve factors: predictor and corrector of each increment */
        ck_assert_int_eq(s.refactorizations, 4);
        ck_assert_int_eq(s.krylov_iterations, 0);
    }
    done(&w);
}
END_TEST

static void penalty(fbf_body_def *def) { def->bc = FBF_BC_PENALTY; }

/* _i: 0 one new fix (a row), 1 a freed fix, 2 under the penalty, 3 more new fixes than rows. */
START_TEST(plan_fixes_as_rows_or_refactor)
{
    planned w;
    int i, fixed = 0;
    plan_body(&w, FBF_MODE_LINEAR, FBF_SOLVER_BLOCK, _i == 2 ? penalty : NULL);
    pull(w.b, 100, -0.05);
    ck_assert_int_eq(step_stats(w.b, 1).refactorizations, 1);
    for (i = 0; i < w.m.vertex_count && fixed < (_i == 3 ? 49 : 1); i++) {
        const double *x = w.m.positions + 3 * i;
        if (_i == 1 || x[2] >= 0.8 - 1e-9 || i == 100) continue; /* (1: frees one instead) */
        ck_assert_int_eq(fbf_body_fix(w.b, i, FBF_AXIS_ALL), FBF_OK);
        fixed++;
    }
    if (_i == 1) {
        for (i = 0; i < w.m.vertex_count; i++)
            if (w.m.positions[3 * i + 2] >= 0.8 - 1e-9) break;
        ck_assert_int_eq(fbf_body_fix(w.b, i, 0), FBF_OK);
    }
    pull(w.b, 100, -0.1);
    ck_assert_int_eq(step_stats(w.b, 1).refactorizations, _i == 0 ? 0 : 1);
    done(&w);
}
END_TEST

static void euler(fbf_body_def *def) { def->stepping = FBF_STEPPING_EULER; }

static void euler_estimated(fbf_body_def *def)
{
    def->stepping = FBF_STEPPING_EULER;
    def->tolerance = 1.0; /* an estimate, never a halving */
}

/* A corrector is taken when the load depends on the shape (a changing acceleration under the
 * paper's Euler loads on the current shape, with a tolerance to estimate against), not when it
 * would repeat the predictor (a force; linear midpoint's loads, the rest shape's), nor under
 * Euler without a tolerance: max_error is its estimate. _i: midpoint, Euler, Euler estimated. */
START_TEST(plan_corrector_only_where_it_differs)
{
    const double g[3] = {0.0, 0.0, -2.0};
    void (*const adjust[3])(fbf_body_def *) = {NULL, euler, euler_estimated};
    planned w;
    plan_body(&w, FBF_MODE_LINEAR, FBF_SOLVER_BLOCK, adjust[_i]);
    pull(w.b, 100, -0.05);
    ck_assert_double_eq(step_stats(w.b, 1).max_error, 0.0); /* a force only: no corrector */
    ck_assert_int_eq(fbf_body_set_acceleration(w.b, g), FBF_OK);
    if (_i == 2) ck_assert_double_gt(step_stats(w.b, 1).max_error, 0.0);
    else ck_assert_double_eq(step_stats(w.b, 1).max_error, 0.0);
    done(&w);
}
END_TEST

Suite *rows_suite(void)
{
    Suite *s = suite_create("rows");
    TCase *dense = tcase_create("dense_small");
    TCase *state = tcase_create("state");
    TCase *plan = tcase_create("planner");
    tcase_add_test(dense, spd_factor_by_hand);
    tcase_add_test(dense, spd_factor_refuses_by_its_floor);
    tcase_add_test(dense, dense_solve_pivots_by_hand);
    tcase_add_test(state, state_save_restore_by_hand);
    tcase_add_test(state, state_hash_copy_reset_by_hand);
    tcase_add_test(state, state_grabs_by_hand);
    tcase_set_timeout(plan, 60);
    tcase_add_test(plan, plan_drag_frame_by_columns_unless_a_tool);
    tcase_add_test(plan, plan_no_columns_without_room);
    tcase_add_loop_test(plan, plan_nonlinear_iterates_where_the_solver_preconditions, 0, 2);
    tcase_add_loop_test(plan, plan_fixes_as_rows_or_refactor, 0, 4);
    tcase_add_loop_test(plan, plan_corrector_only_where_it_differs, 0, 3);
    suite_add_tcase(s, dense);
    suite_add_tcase(s, state);
    suite_add_tcase(s, plan);
    return s;
}
