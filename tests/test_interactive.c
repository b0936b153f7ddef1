/* Issue 13, interactive rates: nonlinear increments by conjugate gradients on the factor in hand
 * (equal to refactoring every increment to 1e-8 of |u|, on the sphere, liver2 and the culled
 * torus, with both boundary conditions), the refactor bound and fbf_body_refactor. */
#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <pthread.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

typedef enum shape { SPHERE, LIVER2, TORUS } shape;

static void make_mesh(shape s, fbf_mesh *m)
{
    char path[1024], err[256] = "";
    fbf_status st;
    if (s == SPHERE) st = fbf_mesh_icosphere(2, 1.0, NULL, m);
    else if (s == TORUS) st = fbf_mesh_torus(1.0, 0.3, 24, 8, NULL, m);
    else st = fbf_mesh_load_obj(test_mesh_path("liver2.obj", path, sizeof path), NULL, m, err,
                                sizeof err);
    ck_assert_msg(st == FBF_OK, "mesh %d: %s (%s)", (int)s, fbf_status_string(st), err);
}

/* The highest rest z of m, and the lowest. */
static void z_range(const fbf_mesh *m, double *lo, double *hi)
{
    int i;
    *lo = HUGE_VAL;
    *hi = -HUGE_VAL;
    for (i = 0; i < m->vertex_count; i++) {
        *lo = fmin(*lo, m->positions[3 * i + 2]);
        *hi = fmax(*hi, m->positions[3 * i + 2]);
    }
}

/* A body of shape s (the torus culled) in mode, its top tenth fixed. */
static fbf_body *new_body(const fbf_mesh *m, shape s, fbf_bc bc, fbf_mode mode,
                          int refactor_iterations, size_t cap, fbf_solver solver)
{
    fbf_body_def def = test_def_for_mesh(m);
    fbf_body *b = NULL;
    char err[256] = "";
    double lo, hi;
    fbf_status st;
    def.mode = mode;
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 1.0;
    def.cull_concave = s == TORUS;
    def.bc = bc;
    def.refactor_iterations = refactor_iterations;
    def.column_cache_bytes = cap;
    def.solver = solver;
    st = fbf_body_create_ex(&def, &b, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "create: %s (%s)", fbf_status_string(st), err);
    z_range(m, &lo, &hi);
    ck_assert_int_eq(test_fix_z_at_least(b, m, hi - 0.1 * (hi - lo)), FBF_OK);
    return b;
}

/* Nonlinear mode with BLOCK, the solver whose factor CG preconditions with (the culled torus
 * too: AUTO would give it SPARSE, which refactors). */
static fbf_body *nonlinear_body(const fbf_mesh *m, shape s, fbf_bc bc, int refactor_iterations)
{
    return new_body(m, s, bc, FBF_MODE_NONLINEAR, refactor_iterations,
                    FBF_DEFAULT_COLUMN_CACHE_BYTES, FBF_SOLVER_BLOCK);
}

/* Linear mode with the column cache cap. */
static fbf_body *linear_body(const fbf_mesh *m, shape s, fbf_bc bc, size_t cap)
{
    return new_body(m, s, bc, FBF_MODE_LINEAR, FBF_DEFAULT_REFACTOR_ITERATIONS, cap,
                    FBF_SOLVER_AUTO);
}

static void step_ok(fbf_body *b, int increments)
{
    fbf_status st = fbf_body_step(b, increments);
    ck_assert_msg(st == FBF_OK, "step(%d): %s (%s)", increments, fbf_status_string(st),
                  fbf_body_last_error(b));
}

/* A drag: gravity, and a force on the lowest vertex that grows frame by frame. */
static void drag_frame(fbf_body *b, const fbf_mesh *m, int frame)
{
    const double a[3] = {0.0, 0.0, -0.5};
    double lo, hi, f[3];
    int i, v = 0;
    z_range(m, &lo, &hi);
    for (i = 1; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] < m->positions[3 * v + 2]) v = i;
    f[0] = 0.02 * frame * (hi - lo);
    f[1] = 0.0;
    f[2] = -0.01 * frame * (hi - lo);
    ck_assert_int_eq(fbf_body_set_acceleration(b, a), FBF_OK);
    ck_assert_int_eq(fbf_body_set_force(b, v, f), FBF_OK);
}


/* max |x_a - x_b| over max |x_a - rest|. */
static double relative_difference(const fbf_body *a, const fbf_body *b, const fbf_mesh *m)
{
    double *xa = test_positions(a), *xb = test_positions(b), diff = 0.0, u = 0.0;
    int k;
    for (k = 0; k < 3 * m->vertex_count; k++) {
        diff = fmax(diff, fabs(xa[k] - xb[k]));
        u = fmax(u, fabs(xa[k] - m->positions[k]));
    }
    free(xa);
    free(xb);
    ck_assert(u > 0.0);
    return diff / u;
}

static fbf_step_stats stats_of(const fbf_body *b)
{
    fbf_step_stats s;
    ck_assert_int_eq(fbf_body_get_stats(b, &s), FBF_OK);
    return s;
}

/* Frames of a drag on the refactoring body and on the iterating one: the same shapes to 1e-8
 * of |u|, with fewer factorizations and some CG iterations. */
static void compare_drag(shape s, fbf_bc bc)
{
    fbf_mesh m;
    fbf_body *ref, *cg;
    int frame, factorizations[2] = {0, 0}, iterations = 0;
    make_mesh(s, &m);
    ref = nonlinear_body(&m, s, bc, 0);
    cg = nonlinear_body(&m, s, bc, FBF_DEFAULT_REFACTOR_ITERATIONS);
    for (frame = 1; frame <= 3; frame++) {
        drag_frame(ref, &m, frame);
        drag_frame(cg, &m, frame);
        step_ok(ref, 1);
        step_ok(cg, 1);
        factorizations[0] += stats_of(ref).refactorizations;
        factorizations[1] += stats_of(cg).refactorizations;
        iterations += stats_of(cg).krylov_iterations;
        ck_assert_int_eq(stats_of(ref).krylov_iterations, 0);
        ck_assert_msg(relative_difference(ref, cg, &m) <= 1e-8,
                      "shape %d bc %d frame %d: %.3g of |u| apart", (int)s, (int)bc, frame,
                      relative_difference(ref, cg, &m));
    }
    ck_assert_int_eq(factorizations[0], 3 * 2); /* midpoint: two per increment */
    ck_assert_msg(factorizations[1] <= 1, "%d factorizations", factorizations[1]);
    ck_assert_msg(iterations > 0, "no CG iteration");
    fbf_body_destroy(ref);
    fbf_body_destroy(cg);
    fbf_mesh_free(&m);
}

START_TEST(cg_equals_refactoring)
{
    const shape shapes[3] = {SPHERE, LIVER2, TORUS};
    const fbf_bc bcs[2] = {FBF_BC_ELIMINATE, FBF_BC_PENALTY};
    compare_drag(shapes[_i / 2], bcs[_i % 2]);
}
END_TEST

/* A bound of one iteration cannot be met: every solve falls back to a factorization of its
 * shape, and the answers are those of refactoring. */
START_TEST(cg_bound_refactors)
{
    fbf_mesh m;
    fbf_body *ref, *cg;
    int frame;
    make_mesh(SPHERE, &m);
    ref = nonlinear_body(&m, SPHERE, FBF_BC_ELIMINATE, 0);
    cg = nonlinear_body(&m, SPHERE, FBF_BC_ELIMINATE, 1);
    for (frame = 1; frame <= 2; frame++) {
        drag_frame(ref, &m, frame);
        drag_frame(cg, &m, frame);
        step_ok(ref, 1);
        step_ok(cg, 1);
        ck_assert_int_eq(stats_of(cg).refactorizations, 2);
        ck_assert_msg(relative_difference(ref, cg, &m) <= 1e-12, "%.3g",
                      relative_difference(ref, cg, &m));
    }
    fbf_body_destroy(ref);
    fbf_body_destroy(cg);
    fbf_mesh_free(&m);
}
END_TEST

/* fbf_body_refactor: the next step preconditions with the current shape's factor; it changes
 * no state; a body no fix holds is refused with a message. */
START_TEST(refactor_call)
{
    fbf_mesh m;
    fbf_body *b, *loose, *bad = NULL;
    fbf_body_def def;
    unsigned long long before;
    make_mesh(SPHERE, &m);
    b = nonlinear_body(&m, SPHERE, FBF_BC_ELIMINATE, FBF_DEFAULT_REFACTOR_ITERATIONS);
    drag_frame(b, &m, 3);
    step_ok(b, 1);
    before = fbf_body_state_hash(b);
    ck_assert_int_eq(fbf_body_refactor(b), FBF_OK);
    ck_assert(fbf_body_state_hash(b) == before);
    drag_frame(b, &m, 4);
    step_ok(b, 1);
    ck_assert_int_eq(stats_of(b).refactorizations, 0);
    ck_assert_int_gt(stats_of(b).krylov_iterations, 0);
    ck_assert_int_eq(fbf_body_refactor(NULL), FBF_E_INVALID_ARGUMENT);
    def = test_def_for_mesh(&m);
    def.mode = FBF_MODE_NONLINEAR;
    ck_assert_int_eq(fbf_body_create(&def, &loose), FBF_OK);
    ck_assert_int_eq(fbf_body_refactor(loose), FBF_E_SINGULAR);
    ck_assert_str_ne(fbf_body_last_error(loose), "");
    def.refactor_iterations = -1;
    ck_assert_int_eq(fbf_body_create(&def, &bad), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(bad);
    fbf_body_destroy(loose);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Drag frames from cached columns (linear mode).
 */

/* The vertex of m with the k-th lowest z (k from 0; ties by index). */
static int low_vertex(const fbf_mesh *m, int k)
{
    int i, j;
    for (i = 0; i < m->vertex_count; i++) {
        const double zi = m->positions[3 * i + 2];
        int below = 0;
        for (j = 0; j < m->vertex_count; j++) {
            const double zj = m->positions[3 * j + 2];
            below += zj < zi || (zj == zi && j < i);
        }
        if (below == k) return i;
    }
    return -1;
}

static void pull(fbf_body *b, const fbf_mesh *m, int vertex, double size)
{
    double lo, hi, f[3];
    z_range(m, &lo, &hi);
    f[0] = 0.01 * size * (hi - lo);
    f[1] = -0.005 * size * (hi - lo);
    f[2] = -0.01 * size * (hi - lo);
    ck_assert_int_eq(fbf_body_set_force(b, vertex, f), FBF_OK);
}

/* Frames of a drag (gravity first, then forces on the three lowest vertices in turn) on a body
 * that solves and one that combines columns under cap: equal to 1e-10 of |u|. */
static void compare_columns(shape s, fbf_bc bc, size_t cap, int expect_columns)
{
    const double g[3] = {0.0, 0.0, -0.5};
    fbf_mesh m;
    fbf_body *solve, *cols;
    int frame, by_columns = 0;
    make_mesh(s, &m);
    solve = linear_body(&m, s, bc, 0);
    cols = linear_body(&m, s, bc, cap);
    ck_assert_int_eq(fbf_body_set_acceleration(solve, g), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(cols, g), FBF_OK);
    for (frame = 0; frame < 8; frame++) {
        if (frame > 0) { /* frame 0: gravity, every vertex loaded: the solve */
            pull(solve, &m, low_vertex(&m, frame % 3), frame);
            pull(cols, &m, low_vertex(&m, frame % 3), frame);
        }
        step_ok(solve, 1);
        step_ok(cols, 1);
        ck_assert_int_eq(stats_of(solve).column_solves, 0);
        by_columns += stats_of(cols).column_solves;
        ck_assert_msg(relative_difference(solve, cols, &m) <= 1e-10,
                      "shape %d bc %d frame %d: %.3g of |u| apart", (int)s, (int)bc, frame,
                      relative_difference(solve, cols, &m));
    }
    if (expect_columns) ck_assert_int_eq(by_columns, 7); /* every frame after the first */
    else ck_assert_int_eq(by_columns, 0);
    fbf_body_destroy(solve);
    fbf_body_destroy(cols);
    fbf_mesh_free(&m);
}

START_TEST(columns_equal_solving)
{
    const shape shapes[3] = {SPHERE, LIVER2, TORUS};
    const fbf_bc bcs[2] = {FBF_BC_ELIMINATE, FBF_BC_PENALTY};
    compare_columns(shapes[_i / 2], bcs[_i % 2], FBF_DEFAULT_COLUMN_CACHE_BYTES, 1);
}
END_TEST

/* Room for two vertices' columns while three take turns: each frame evicts the oldest, and the
 * answers do not change; a cap below one vertex's columns solves. */
START_TEST(columns_evicted)
{
    fbf_mesh m;
    size_t one;
    make_mesh(SPHERE, &m);
    one = 3 * (3 * (size_t)m.vertex_count + 2) * sizeof(double);
    fbf_mesh_free(&m);
    compare_columns(SPHERE, FBF_BC_ELIMINATE, 2 * one, 1);
    compare_columns(SPHERE, FBF_BC_ELIMINATE, one - 1, 0);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * New fixes as constraints on the factor (linear mode).
 */

static double *reactions(const fbf_body *b)
{
    double *r = malloc(3 * (size_t)fbf_body_vertex_count(b) * sizeof *r);
    ck_assert_ptr_nonnull(r);
    ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
    return r;
}

/* max |r_a - r_b| over max |r_a|. */
static double reaction_difference(const fbf_body *a, const fbf_body *b)
{
    double *ra = reactions(a), *rb = reactions(b), diff = 0.0, size = 0.0;
    int k;
    for (k = 0; k < 3 * fbf_body_vertex_count(a); k++) {
        diff = fmax(diff, fabs(ra[k] - rb[k]));
        size = fmax(size, fabs(ra[k]));
    }
    free(ra);
    free(rb);
    return diff / size;
}

/* Under gravity, then `count` of the lowest vertices fixed where they are, one of them moved as
 * a support and another pulled: the body that refactors (fbf_body_refactor after the fixes) and
 * the one that holds them as constraints agree to tol of |u| and of the reactions. */
static void compare_new_fixes(shape s, fbf_bc bc, int count, double tol)
{
    const double g[3] = {0.0, 0.0, -0.5};
    fbf_mesh m;
    fbf_body *body[2];
    double lo, hi;
    int k, i, frame;
    make_mesh(s, &m);
    z_range(&m, &lo, &hi);
    for (k = 0; k < 2; k++) {
        body[k] = linear_body(&m, s, bc, FBF_DEFAULT_COLUMN_CACHE_BYTES);
        ck_assert_int_eq(fbf_body_set_acceleration(body[k], g), FBF_OK);
        step_ok(body[k], 1);
    }
    for (frame = 1; frame <= 3; frame++) {
        const int held = low_vertex(&m, 0);
        double u[3];
        for (k = 0; k < 2; k++) {
            double *x = test_positions(body[k]);
            for (i = 0; frame == 1 && i < count; i++)
                ck_assert_int_eq(fbf_body_fix(body[k], low_vertex(&m, i), FBF_AXIS_ALL),
                                 FBF_OK);
            for (i = 0; i < 3; i++) u[i] = x[3 * held + i] - m.positions[3 * held + i];
            u[0] += 0.002 * frame * (hi - lo); /* the support moves sideways */
            ck_assert_int_eq(fbf_body_set_displacement(body[k], held, u), FBF_OK);
            pull(body[k], &m, low_vertex(&m, count + 2), 0.2 * frame);
            if (k == 0) ck_assert_int_eq(fbf_body_refactor(body[k]), FBF_OK);
            step_ok(body[k], 1);
            free(x);
        }
        ck_assert_int_eq(stats_of(body[0]).refactorizations, 0); /* done by fbf_body_refactor */
        if (count <= 16 && bc == FBF_BC_ELIMINATE)
            ck_assert_int_eq(stats_of(body[1]).refactorizations, 0);
        else /* more than the constraints hold, or the penalty's fixes: refactored */
            ck_assert_int_eq(stats_of(body[1]).refactorizations, frame == 1);
        ck_assert_msg(relative_difference(body[0], body[1], &m) <= tol,
                      "shape %d bc %d frame %d: %.3g of |u| apart", (int)s, (int)bc, frame,
                      relative_difference(body[0], body[1], &m));
        ck_assert_msg(reaction_difference(body[0], body[1]) <= tol, "reactions %.3g apart",
                      reaction_difference(body[0], body[1]));
    }
    for (k = 0; k < 2; k++) fbf_body_destroy(body[k]);
    fbf_mesh_free(&m);
}

START_TEST(new_fixes_equal_refactoring)
{
    const shape shapes[3] = {SPHERE, LIVER2, TORUS};
    const fbf_bc bcs[2] = {FBF_BC_ELIMINATE, FBF_BC_PENALTY};
    const fbf_bc bc = bcs[_i % 2];
    compare_new_fixes(shapes[_i / 2], bc, 1, bc == FBF_BC_ELIMINATE ? 1e-10 : 1e-12);
    compare_new_fixes(shapes[_i / 2], bc, 4, bc == FBF_BC_ELIMINATE ? 1e-10 : 1e-12);
}
END_TEST

/* More new axes than constraints hold (17 vertices: 51 > FBF__MAX_CONSTRAINTS) refactor once;
 * a freed axis refactors. */
START_TEST(many_fixes_refactor)
{
    fbf_mesh m;
    fbf_body *b;
    int v;
    compare_new_fixes(SPHERE, FBF_BC_ELIMINATE, 17, 1e-12);
    make_mesh(SPHERE, &m);
    b = linear_body(&m, SPHERE, FBF_BC_ELIMINATE, FBF_DEFAULT_COLUMN_CACHE_BYTES);
    pull(b, &m, low_vertex(&m, 0), 1.0);
    step_ok(b, 1);
    ck_assert_int_eq(fbf_body_fix(b, low_vertex(&m, 1), FBF_AXIS_Y), FBF_OK);
    step_ok(b, 1);
    ck_assert_int_eq(stats_of(b).refactorizations, 0);
    for (v = 0; fbf_body_is_fixed(b, v) != FBF_AXIS_ALL; v++) continue;
    ck_assert_int_eq(fbf_body_fix(b, v, FBF_AXIS_X), FBF_OK); /* frees y and z */
    step_ok(b, 1);
    ck_assert_int_eq(stats_of(b).refactorizations, 1);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Copies that share the factor.
 */

static fbf_body *clone_of(fbf_body *b)
{
    fbf_body *c = NULL;
    fbf_status st = fbf_body_clone(b, &c);
    ck_assert_msg(st == FBF_OK, "clone: %s (%s)", fbf_status_string(st), fbf_body_last_error(b));
    return c;
}

/* Frames 1..frames of a drag with a new fix at frame 2. */
static void drag_frames(fbf_body *b, const fbf_mesh *m, int first, int last)
{
    int frame;
    for (frame = first; frame <= last; frame++) {
        drag_frame(b, m, frame);
        if (frame == 2) ck_assert_int_eq(fbf_body_fix(b, low_vertex(m, 3), FBF_AXIS_Z), FBF_OK);
        step_ok(b, 1);
    }
}

/* A copy made after three frames steps as the original does, bit for bit, in both modes and
 * with a solver that shares (BLOCK) and one that does not (SPARSE); and a body never copied
 * steps as the original. */
START_TEST(clone_steps_like_original)
{
    const fbf_mode mode = _i / 2 ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR;
    const fbf_solver solver = _i % 2 ? FBF_SOLVER_SPARSE : FBF_SOLVER_BLOCK;
    fbf_mesh m;
    fbf_body *orig, *copy, *alone;
    if (!test_solver_or_skip(solver)) return; /* built without SuiteSparse */
    make_mesh(SPHERE, &m);
    orig = new_body(&m, SPHERE, FBF_BC_ELIMINATE, mode, FBF_DEFAULT_REFACTOR_ITERATIONS,
                    FBF_DEFAULT_COLUMN_CACHE_BYTES, solver);
    alone = new_body(&m, SPHERE, FBF_BC_ELIMINATE, mode, FBF_DEFAULT_REFACTOR_ITERATIONS,
                     FBF_DEFAULT_COLUMN_CACHE_BYTES, solver);
    drag_frames(orig, &m, 1, 3);
    drag_frames(alone, &m, 1, 3);
    copy = clone_of(orig);
    ck_assert(fbf_body_state_hash(copy) == fbf_body_state_hash(orig));
    ck_assert_double_eq(fbf_body_volume(copy), fbf_body_volume(orig));
    drag_frames(copy, &m, 4, 6);
    drag_frames(orig, &m, 4, 6);
    drag_frames(alone, &m, 4, 6);
    ck_assert(fbf_body_state_hash(alone) == fbf_body_state_hash(orig));
    if (solver == FBF_SOLVER_BLOCK) { /* the shared factor: the same operations */
        ck_assert(fbf_body_state_hash(copy) == fbf_body_state_hash(orig));
        ck_assert_double_le(reaction_difference(orig, copy), 0.0);
    } else { /* a factor of its own, of the fixes (shape) now: agrees to the CG tolerance */
        ck_assert_double_le(relative_difference(orig, copy, &m), 1e-8);
        ck_assert_double_le(reaction_difference(orig, copy), 1e-8);
    }
    fbf_body_destroy(orig);
    drag_frames(copy, &m, 7, 8); /* the shared factor outlives the original */
    drag_frames(alone, &m, 7, 8);
    if (solver == FBF_SOLVER_BLOCK)
        ck_assert(fbf_body_state_hash(alone) == fbf_body_state_hash(copy));
    fbf_body_destroy(copy);
    fbf_body_destroy(alone);
    fbf_mesh_free(&m);
}
END_TEST

/* Ten copies of a linear body (2,562 vertices) hold one factor: the ten add less than the
 * factor's N^2 / 2 doubles, and step without factoring. */
START_TEST(clones_share_the_factor)
{
    test_alloc state;
    fbf_allocator a;
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *orig, *copy[10];
    size_t before, factor_bytes;
    int k;
    memset(&state, 0, sizeof state);
    a = test_allocator(&state);
    ck_assert_int_eq(fbf_mesh_icosphere(4, 1.0, NULL, &m), FBF_OK);
    def = test_def_for_mesh(&m);
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 1.0;
    def.allocator = &a;
    ck_assert_int_eq(fbf_body_create(&def, &orig), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(orig, &m, 0.8), FBF_OK);
    pull(orig, &m, low_vertex(&m, 0), 0.1);
    step_ok(orig, 1);
    factor_bytes = (size_t)m.vertex_count * m.vertex_count / 2 * sizeof(double);
    before = state.live_bytes;
    for (k = 0; k < 10; k++) copy[k] = clone_of(orig);
    ck_assert_msg(state.live_bytes - before < factor_bytes, "10 copies: %zu bytes, the factor "
                  "%zu", state.live_bytes - before, factor_bytes);
    for (k = 0; k < 10; k++) {
        pull(copy[k], &m, low_vertex(&m, k), 0.1);
        step_ok(copy[k], 1);
        ck_assert_int_eq(stats_of(copy[k]).refactorizations, 0);
    }
    for (k = 0; k < 10; k++) fbf_body_destroy(copy[k]);
    fbf_body_destroy(orig);
    ck_assert_int_eq(state.live, 0);
    fbf_mesh_free(&m);
}
END_TEST

typedef struct frames_job {
    fbf_body *b;
    const fbf_mesh *m;
} frames_job;

static void *run_frames(void *arg)
{
    frames_job *job = arg;
    int frame;
    for (frame = 4; frame <= 9; frame++) {
        drag_frame(job->b, job->m, frame);
        if (fbf_body_step(job->b, 1) != FBF_OK) return job;
    }
    return NULL;
}

/* Copies sharing one factor step on two threads at once (nonlinear mode: the factor
 * preconditions both) and end as a copy that stepped alone. */
START_TEST(clones_on_threads)
{
    fbf_mesh m;
    fbf_body *orig, *copy[2];
    frames_job jobs[2];
    pthread_t thread[2];
    void *failed;
    int k;
    make_mesh(SPHERE, &m);
    orig = nonlinear_body(&m, SPHERE, FBF_BC_ELIMINATE, FBF_DEFAULT_REFACTOR_ITERATIONS);
    drag_frames(orig, &m, 1, 3);
    for (k = 0; k < 2; k++) {
        copy[k] = clone_of(orig);
        jobs[k].b = copy[k];
        jobs[k].m = &m;
        ck_assert_int_eq(pthread_create(&thread[k], NULL, run_frames, &jobs[k]), 0);
    }
    ck_assert_ptr_null(run_frames(&(frames_job){orig, &m}));
    for (k = 0; k < 2; k++) {
        ck_assert_int_eq(pthread_join(thread[k], &failed), 0);
        ck_assert_ptr_null(failed);
        ck_assert(fbf_body_state_hash(copy[k]) == fbf_body_state_hash(orig));
        fbf_body_destroy(copy[k]);
    }
    fbf_body_destroy(orig);
    fbf_mesh_free(&m);
}
END_TEST

/* Copies sharing the original's model and factor step on two threads while the main thread
 * destroys the original and a third copy: the shared reference counts are atomic (make tsan
 * runs this case). */
START_TEST(clones_step_while_the_original_goes)
{
    fbf_mesh m;
    fbf_body *orig, *copy[3];
    frames_job jobs[2];
    pthread_t thread[2];
    void *failed;
    int k;
    make_mesh(SPHERE, &m);
    orig = new_body(&m, SPHERE, FBF_BC_ELIMINATE, FBF_MODE_LINEAR,
                    FBF_DEFAULT_REFACTOR_ITERATIONS, FBF_DEFAULT_COLUMN_CACHE_BYTES,
                    FBF_SOLVER_BLOCK);
    drag_frames(orig, &m, 1, 3);
    for (k = 0; k < 3; k++) copy[k] = clone_of(orig);
    for (k = 0; k < 2; k++) {
        jobs[k].b = copy[k];
        jobs[k].m = &m;
        ck_assert_int_eq(pthread_create(&thread[k], NULL, run_frames, &jobs[k]), 0);
    }
    fbf_body_destroy(orig); /* while the copies step */
    fbf_body_destroy(copy[2]);
    for (k = 0; k < 2; k++) {
        ck_assert_int_eq(pthread_join(thread[k], &failed), 0);
        ck_assert_ptr_null(failed);
    }
    ck_assert(fbf_body_get_state_hash(copy[0]) == fbf_body_get_state_hash(copy[1]));
    fbf_body_destroy(copy[0]);
    fbf_body_destroy(copy[1]);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(clone_refused)
{
    fbf_mesh m;
    fbf_body *b, *c = (fbf_body *)&m;
    fbf_tool_def tool = fbf_default_tool_def();
    int id;
    make_mesh(SPHERE, &m);
    b = linear_body(&m, SPHERE, FBF_BC_ELIMINATE, 0);
    ck_assert_int_eq(fbf_body_clone(NULL, &c), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(c);
    ck_assert_int_eq(fbf_body_clone(b, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_str_ne(fbf_body_last_error(b), "");
    ck_assert_int_eq(fbf_body_add_tool(b, &tool, &id), FBF_OK);
    ck_assert_int_eq(fbf_body_clone(b, &c), FBF_E_UNSUPPORTED);
    ck_assert_ptr_null(c);
    ck_assert_ptr_nonnull(strstr(fbf_body_last_error(b), "tools"));
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The fuzzer's findings (tests/fuzz/corpus/api/crash-*.bin of 0.4.0).
 */

/* new-fix-held-as-a-row-on-an-ill-conditioned-body (0.7.0's CI): a soft body (Y = 0.3) under
 * a huge load, a vertex fixed after the factor (held as a row on it) and a step: the fixed axis
 * stays exactly where the fix put it. Before, the constraint's solve through W and the volume
 * Newton's direction with the row held left it off by their rounding times W's condition: the
 * fuzzer saw a fixed vertex move by 1e-8 of its position. */
START_TEST(new_fix_holds_exactly_on_a_soft_body)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    const double g1[3] = {0.0, 0.0, -0.3}, g2[3] = {0.0, 0.0, -0.4};
    double before[3 * 162], after[3 * 162];
    int v, i;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    def.young[0] = def.young[1] = def.young[2] = 0.3;
    def.surface_tension = 0.03;
    def.max_increment_displacement = INFINITY;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8 - 1e-9), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g1), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    for (v = 0, i = 1; i < m.vertex_count; i++) /* the lowest, far from the support */
        if (m.positions[3 * i + 2] < m.positions[3 * v + 2]) v = i;
    ck_assert_int_eq(fbf_body_fix(b, v, FBF_AXIS_X | FBF_AXIS_Y), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(b, before), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g2), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(b, after), FBF_OK);
    ck_assert_msg(after[3 * v] == before[3 * v] && after[3 * v + 1] == before[3 * v + 1],
                  "the new fix moved: x %.17g -> %.17g, y %.17g -> %.17g", before[3 * v],
                  after[3 * v], before[3 * v + 1], after[3 * v + 1]);
    ck_assert_msg(fabs(after[3 * v + 2] - before[3 * v + 2]) > 1e-6, "z did not move");
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* crash-clone-reactions-without-factor: a linear copy that does not share the factor (SPARSE)
 * reads its reactions, changes a fix and its modulus before its first step; the reactions are
 * the original's. */
START_TEST(clone_without_factor_reactions)
{
    fbf_mesh m;
    fbf_body *orig, *copy;
    double young[3] = {4.0, 4.0, 4.0};
    if (!test_solver_or_skip(FBF_SOLVER_SPARSE)) return;
    make_mesh(SPHERE, &m);
    orig = new_body(&m, SPHERE, FBF_BC_ELIMINATE, FBF_MODE_LINEAR, 0,
                    FBF_DEFAULT_COLUMN_CACHE_BYTES, FBF_SOLVER_SPARSE);
    drag_frames(orig, &m, 1, 3);
    copy = clone_of(orig);
    ck_assert_double_le(reaction_difference(orig, copy), 1e-14);
    ck_assert_int_eq(fbf_body_fix(copy, low_vertex(&m, 5), FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_young(copy, young), FBF_OK);
    drag_frames(copy, &m, 4, 4);
    fbf_body_destroy(orig);
    fbf_body_destroy(copy);
    fbf_mesh_free(&m);
}
END_TEST

/* crash-clone-reactions-short-def: a body made of a def cut at young (struct_size: every field
 * from young on takes its default) gets its material from the setters; its copy has the same
 * reactions at once and, each refactoring, steps as the original, bit for bit (the copy used to
 * be made of the host's struct_size again: Y = 1, gamma 0 and density 1 under a factor of
 * Y = 4). */
START_TEST(clone_short_def_material)
{
    const double young[3] = {4.0, 4.0, 4.0}, g[3] = {0.0, 0.0, -0.5};
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *orig, *copy;
    double lo, hi;
    make_mesh(SPHERE, &m);
    def = test_def_for_mesh(&m);
    def.struct_size = offsetof(fbf_body_def, young);
    ck_assert_int_eq(fbf_body_create(&def, &orig), FBF_OK);
    z_range(&m, &lo, &hi);
    ck_assert_int_eq(test_fix_z_at_least(orig, &m, hi - 0.1 * (hi - lo)), FBF_OK);
    ck_assert_int_eq(fbf_body_set_young(orig, young), FBF_OK);
    ck_assert_int_eq(fbf_body_set_surface_tension(orig, 0.5), FBF_OK);
    ck_assert_int_eq(fbf_body_set_density(orig, 2.0), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(orig, g), FBF_OK);
    step_ok(orig, 2);
    copy = clone_of(orig);
    ck_assert_double_le(reaction_difference(orig, copy), 0.0);
    ck_assert_int_eq(fbf_body_refactor(orig), FBF_OK);
    ck_assert_int_eq(fbf_body_refactor(copy), FBF_OK);
    pull(orig, &m, low_vertex(&m, 0), 1.0);
    pull(copy, &m, low_vertex(&m, 0), 1.0);
    step_ok(orig, 1);
    step_ok(copy, 1);
    ck_assert(fbf_body_state_hash(copy) == fbf_body_state_hash(orig));
    ck_assert_double_le(reaction_difference(orig, copy), 0.0);
    fbf_body_destroy(orig);
    fbf_body_destroy(copy);
    fbf_mesh_free(&m);
}
END_TEST

/* A refactorization of linear mode that runs out of memory leaves the body as it was: it
 * factors the rest shape's geometry and used to keep it on failure (the vertex areas of the
 * rest shape on a deformed body; fuzzer). Every allocation of fbf_body_refactor fails once, on
 * a body whose factor a copy shares (so that refactoring allocates one). */
START_TEST(failed_refactor_keeps_geometry)
{
    const fbf_bc bc = _i ? FBF_BC_PENALTY : FBF_BC_ELIMINATE;
    const double g[3] = {0.0, 0.0, -0.5};
    test_alloc state;
    fbf_allocator al;
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b, *copy;
    double lo, hi, *before, *after;
    fbf_status st = FBF_E_NOMEM;
    long k;
    memset(&state, 0, sizeof state);
    al = test_allocator(&state);
    make_mesh(SPHERE, &m);
    def = test_sphere_def(&m, FBF_MODE_LINEAR);
    def.bc = bc;
    def.allocator = &al;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    z_range(&m, &lo, &hi);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, hi - 0.1 * (hi - lo)), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    step_ok(b, 2);
    copy = clone_of(b); /* the factor is shared: refactoring allocates a factor of its own */
    ck_assert_int_eq(fbf_body_fix(b, low_vertex(&m, 0), FBF_AXIS_ALL), FBF_OK);
    before = calloc(3 * (size_t)m.vertex_count, sizeof *before);
    after = calloc(3 * (size_t)m.vertex_count, sizeof *after);
    ck_assert(before && after);
    ck_assert_int_eq(fbf_body_get_vertex_areas(b, before), FBF_OK);
    for (k = 1; st == FBF_E_NOMEM && k < 1000; k++) {
        state.fail_at = state.calls + k;
        st = fbf_body_refactor(b);
        ck_assert_int_eq(fbf_body_get_vertex_areas(b, after), FBF_OK);
        ck_assert_msg(memcmp(before, after, 3 * (size_t)m.vertex_count * sizeof *after) == 0,
                      "allocation %ld failing changed the vertex areas", k);
    }
    ck_assert_int_eq(st, FBF_OK);
    ck_assert_int_gt(k, 2); /* some allocation did fail */
    state.fail_at = 0;
    free(before);
    free(after);
    fbf_body_destroy(copy);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* A step that fails (a load the body cannot carry) and then one that succeeds end as the
 * success alone, bit for bit: a factor the failed step made is dropped and CG's guesses go back
 * (crash-cg-guesses-after-failed-step), and in linear mode a fix made after the failure is
 * factored as it would have been (crash-constraint-after-failed-step). */
START_TEST(failed_step_forgotten)
{
    const fbf_mode mode = _i ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR;
    fbf_mesh m;
    fbf_body *a, *b;
    double lo, hi, f[3];
    make_mesh(SPHERE, &m);
    z_range(&m, &lo, &hi);
    a = new_body(&m, SPHERE, FBF_BC_ELIMINATE, mode, FBF_DEFAULT_REFACTOR_ITERATIONS,
                 FBF_DEFAULT_COLUMN_CACHE_BYTES, FBF_SOLVER_BLOCK);
    b = new_body(&m, SPHERE, FBF_BC_ELIMINATE, mode, FBF_DEFAULT_REFACTOR_ITERATIONS,
                 FBF_DEFAULT_COLUMN_CACHE_BYTES, FBF_SOLVER_BLOCK);
    if (mode == FBF_MODE_NONLINEAR) { /* a factor and guesses from good frames first */
        drag_frames(a, &m, 1, 2);
        drag_frames(b, &m, 1, 2);
    }
    f[0] = 0.0, f[1] = 0.0, f[2] = -1e3 * (hi - lo); /* tears the lowest vertex away */
    ck_assert_int_eq(fbf_body_set_force(a, low_vertex(&m, 0), f), FBF_OK);
    ck_assert_int_eq(fbf_body_step(a, 1), FBF_E_DIVERGED);
    ck_assert_int_eq(fbf_body_clear_forces(a), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(a, low_vertex(&m, 4), FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(b, low_vertex(&m, 4), FBF_AXIS_ALL), FBF_OK);
    drag_frames(a, &m, 3, 4);
    drag_frames(b, &m, 3, 4);
    ck_assert(fbf_body_state_hash(a) == fbf_body_state_hash(b));
    fbf_body_destroy(a);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

typedef struct fix_case {
    const fbf_mesh *m;
    int vertex;
} fix_case;

/* One attempt of constraints_allocations: a body, a step, a new fix and the step after it. */
static fbf_status new_fix_step(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    const fix_case *c = ctx;
    fbf_body_def def = test_def_for_mesh(c->m);
    fbf_body *b = NULL;
    fbf_status st;
    double lo, hi;
    (void)state;
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.allocator = a;
    if ((st = fbf_body_create(&def, &b)) != FBF_OK) return st;
    z_range(c->m, &lo, &hi);
    if ((st = test_fix_z_at_least(b, c->m, hi - 0.1 * (hi - lo))) == FBF_OK &&
        (st = fbf_body_step(b, 1)) == FBF_OK &&
        (st = fbf_body_fix(b, c->vertex, FBF_AXIS_ALL)) == FBF_OK) {
        pull(b, c->m, low_vertex(c->m, 0), 0.1);
        st = fbf_body_step(b, 1);
        if (st == FBF_E_NOMEM) { /* the next try after a failed allocation must not crash */
            fbf_status again = fbf_body_step(b, 1);
            ck_assert_msg(again == FBF_OK || again == FBF_E_NOMEM, "%s",
                          fbf_status_string(again));
        }
    }
    fbf_body_destroy(b);
    return st;
}

/* crash-constraints-reserve-null-w: every allocation of a step with a new fix may fail, and
 * the body takes the next step. */
START_TEST(constraints_allocations)
{
    fbf_mesh m;
    fix_case c;
    long runs;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    c.m = &m;
    c.vertex = low_vertex(&m, 2);
    runs = for_each_failing_allocation(new_fix_step, &c, 400);
    ck_assert_int_gt(runs, 10);
    fbf_mesh_free(&m);
}
END_TEST

Suite *interactive_suite(void)
{
    Suite *s = suite_create("interactive");
    TCase *t = tcase_create("krylov");
    tcase_set_timeout(t, 120);
    tcase_add_loop_test(t, cg_equals_refactoring, 0, 6);
    tcase_add_test(t, cg_bound_refactors);
    tcase_add_test(t, refactor_call);
    suite_add_tcase(s, t);
    t = tcase_create("columns");
    tcase_set_timeout(t, 120);
    tcase_add_loop_test(t, columns_equal_solving, 0, 6);
    tcase_add_test(t, columns_evicted);
    suite_add_tcase(s, t);
    t = tcase_create("fixes");
    tcase_set_timeout(t, 120);
    tcase_add_loop_test(t, new_fixes_equal_refactoring, 0, 6);
    tcase_add_test(t, many_fixes_refactor);
    suite_add_tcase(s, t);
    t = tcase_create("clone");
    tcase_set_timeout(t, 120);
    tcase_add_loop_test(t, clone_steps_like_original, 0, 4);
    tcase_add_test(t, clones_share_the_factor);
    tcase_add_test(t, clones_on_threads);
    tcase_add_test(t, clones_step_while_the_original_goes);
    tcase_add_test(t, clone_refused);
    suite_add_tcase(s, t);
    t = tcase_create("findings");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, clone_without_factor_reactions);
    tcase_add_test(t, new_fix_holds_exactly_on_a_soft_body);
    tcase_add_test(t, clone_short_def_material);
    tcase_add_loop_test(t, failed_refactor_keeps_geometry, 0, 2);
    tcase_add_loop_test(t, failed_step_forgotten, 0, 2);
    tcase_add_test(t, constraints_allocations);
    suite_add_tcase(s, t);
    return s;
}
