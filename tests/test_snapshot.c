/* The step's snapshot (src/state.h): a step that fails, however it fails, leaves the body bit
 * for bit as it was, and the steps after it are bit for bit those of a twin that never tried it
 * (every solver and mode, with fixes held as constraints, tools pressing and sticking). */
#include "helpers.h"
#include "suites.h"

#include "fiberfluid.h"

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

enum { MAX_N = 700 };

typedef struct reading { /* everything a host can read of a body after a step */
    double x[3 * MAX_N], reaction[3 * MAX_N], contact[3 * MAX_N];
    double pressure, volume;
    unsigned long long hash;
    fbf_tool_contact tool[2];
} reading;

typedef struct twin_case {
    fbf_solver solver;
    fbf_mode mode;
    int tools; /* a plane pressing from below and a sticking sphere from the side */
} twin_case;

typedef struct cancel_state {
    int at; /* cancel after this increment (0: never) */
} cancel_state;

static int cancel_at(int done, int total, void *user)
{
    cancel_state *c = user;
    (void)total;
    return c->at > 0 && done >= c->at;
}

typedef struct world {
    fbf_mesh m;
    fbf_body *a, *b;      /* a fails its steps now and then; b, its twin, never tries them */
    test_alloc alloc;     /* a's allocator */
    fbf_allocator allocator;
    cancel_state cancel;  /* a's progress callback */
    int tool_ids[2];
    int n;
    double force[3];      /* the pull on vertex 3 now */
    int equator;          /* a free vertex on the equator, away from the tools */
} world;

/* The vertex nearest (-1, 0, 0). */
static int equator_vertex(const fbf_mesh *m)
{
    int i, best = 0;
    double d2 = HUGE_VAL;
    for (i = 0; i < m->vertex_count; i++) {
        const double *x = m->positions + 3 * i;
        const double e = (x[0] + 1.0) * (x[0] + 1.0) + x[1] * x[1] + x[2] * x[2];
        if (e < d2) d2 = e, best = i;
    }
    return best;
}

static void read_body(const fbf_body *b, int tools, const int *ids, reading *r)
{
    int t;
    memset(r, 0, sizeof *r);
    ck_assert_int_eq(fbf_body_get_positions(b, r->x), FBF_OK);
    ck_assert_int_eq(fbf_body_get_reactions(b, r->reaction), FBF_OK);
    ck_assert_int_eq(fbf_body_get_contact_forces(b, r->contact), FBF_OK);
    r->pressure = fbf_body_get_pressure(b);
    r->volume = fbf_body_get_volume(b);
    r->hash = (unsigned long long)fbf_body_get_state_hash(b);
    for (t = 0; t < tools; t++) ck_assert_int_eq(fbf_body_get_tool_contact(b, ids[t], &r->tool[t]), FBF_OK);
}

/* The first difference between two readings, or "" (bit for bit). */
static const char *difference(const reading *p, const reading *q, int n, char *buf, size_t size)
{
    const struct { const char *name; const double *a, *b; int len; } arrays[] = {
        {"position", p->x, q->x, 3 * n},
        {"reaction", p->reaction, q->reaction, 3 * n},
        {"contact force", p->contact, q->contact, 3 * n},
        {"pressure", &p->pressure, &q->pressure, 1},
        {"volume", &p->volume, &q->volume, 1},
    };
    int k, i;
    buf[0] = '\0';
    for (k = 0; k < (int)(sizeof arrays / sizeof arrays[0]); k++)
        for (i = 0; i < arrays[k].len; i++)
            if (memcmp(&arrays[k].a[i], &arrays[k].b[i], sizeof(double)) != 0) {
                snprintf(buf, size, "%s %d: %a vs %a", arrays[k].name, i, arrays[k].a[i],
                         arrays[k].b[i]);
                return buf;
            }
    if (p->hash != q->hash) snprintf(buf, size, "state hash %llx vs %llx", p->hash, q->hash);
    else if (memcmp(p->tool, q->tool, sizeof p->tool) != 0) snprintf(buf, size, "a tool's contact");
    return buf;
}

static void add_tools(fbf_body *b, int *ids)
{
    fbf_tool_def plane = fbf_default_tool_def(), ball = fbf_default_tool_def();
    plane.shape = FBF_TOOL_PLANE;
    plane.position[2] = -1.02; /* just below the sphere's bottom: pressed up into it */
    ball.shape = FBF_TOOL_SPHERE;
    ball.radius = 0.5;
    ball.position[0] = 1.48;
    ball.friction = FBF_FRICTION_STICK;
    ck_assert_int_eq(fbf_body_add_tool(b, &plane, &ids[0]), FBF_OK);
    ck_assert_int_eq(fbf_body_add_tool(b, &ball, &ids[1]), FBF_OK);
}

static fbf_body *make_body(world *w, const twin_case *c, int failing)
{
    fbf_body_def def = test_sphere_def(&w->m, c->mode);
    fbf_body *b = NULL;
    def.solver = c->solver;
    if (failing) {
        def.allocator = &w->allocator;
        def.progress = cancel_at;
        def.progress_user = &w->cancel;
    }
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, &w->m, 0.8), FBF_OK);
    return b;
}

/* The same successful call on both bodies. */
#define BOTH(w, call_a, call_b)                                                                \
    do {                                                                                       \
        ck_assert_int_eq(call_a, FBF_OK);                                                      \
        ck_assert_int_eq(call_b, FBF_OK);                                                      \
    } while (0)

/* The next load: gravity, a pull on a low vertex, the tools a little further in. */
static void load(world *w, const twin_case *c, int round)
{
    const double g[3] = {0.3 * round, 0.0, -2.0 - round};
    const double f[3] = {0.05, -0.1 * round, 0.02};
    const double up[3] = {0.0, 0.0, -1.02 + 0.03 * round}, side[3] = {1.48 - 0.03 * round, 0, 0};
    const double q[4] = {0.0, 0.0, 0.0, 1.0};
    BOTH(w, fbf_body_set_acceleration(w->a, g), fbf_body_set_acceleration(w->b, g));
    BOTH(w, fbf_body_set_force(w->a, 3, f), fbf_body_set_force(w->b, 3, f));
    memcpy(w->force, f, sizeof f);
    if (c->tools) {
        BOTH(w, fbf_body_set_tool_pose(w->a, w->tool_ids[0], up, q),
             fbf_body_set_tool_pose(w->b, w->tool_ids[0], up, q));
        BOTH(w, fbf_body_set_tool_pose(w->a, w->tool_ids[1], side, q),
             fbf_body_set_tool_pose(w->b, w->tool_ids[1], side, q));
    }
}

/* a's step fails: the body reads as before, bit for bit. */
static void failed_step_changes_nothing(world *w, const twin_case *c, fbf_status st,
                                        const reading *before, const char *how)
{
    static reading after;
    char where[160];
    ck_assert_msg(st != FBF_OK, "%s: the step succeeded", how);
    read_body(w->a, c->tools ? 2 : 0, w->tool_ids, &after);
    ck_assert_msg(difference(before, &after, w->n, where, sizeof where)[0] == '\0',
                  "%s (%s): the failed step changed %s", how, fbf_status_string(st), where);
}

/* Steps a with one failure of each kind, b never; then both step alike. Every allocation of a
 * step fails in turn in the first round only (the rounds after repeat it at the cost of ~100
 * steps each). */
static void fail_each_way(world *w, const twin_case *c, int round)
{
    static reading before;
    const double huge[3] = {0.0, 0.0, -1e4};
    long k;
    read_body(w->a, c->tools ? 2 : 0, w->tool_ids, &before);
    w->cancel.at = 2; /* cancelled after its second increment */
    failed_step_changes_nothing(w, c, fbf_body_step(w->a, 3), &before, "cancelled");
    w->cancel.at = 0;
    for (k = 1; round == 1 && k <= 400; k++) { /* each allocation of a step fails in turn */
        fbf_status st;
        w->alloc.fail_at = w->alloc.calls + k;
        st = fbf_body_step(w->a, 3);
        w->alloc.fail_at = 0;
        if (st == FBF_OK) break; /* the step allocates fewer: it took it; so does the twin */
        failed_step_changes_nothing(w, c, st, &before, "out of memory");
    }
    if (round == 1) ck_assert_int_le(k, 400); /* the step succeeded in the end */
    else ck_assert_int_eq(fbf_body_step(w->a, 3), FBF_OK);
    ck_assert_int_eq(fbf_body_step(w->b, 3), FBF_OK);
    read_body(w->a, c->tools ? 2 : 0, w->tool_ids, &before);
    ck_assert_int_eq(fbf_body_set_force(w->a, 3, huge), FBF_OK); /* runs away */
    failed_step_changes_nothing(w, c, fbf_body_step(w->a, 1), &before, "diverged");
    ck_assert_int_eq(fbf_body_set_force(w->a, 3, w->force), FBF_OK);
}

static void compare(world *w, const twin_case *c, const char *when)
{
    static reading ra, rb;
    char where[160];
    read_body(w->a, c->tools ? 2 : 0, w->tool_ids, &ra);
    read_body(w->b, c->tools ? 2 : 0, w->tool_ids, &rb);
    ck_assert_msg(difference(&ra, &rb, w->n, where, sizeof where)[0] == '\0',
                  "%s %s%s, %s: the body that failed differs from its twin: %s",
                  fbf_solver_name(c->solver), c->mode == FBF_MODE_LINEAR ? "linear" : "nonlinear",
                  c->tools ? " with tools" : "", when, where);
}

/* A step that factors and fails, and a refactor that runs out of memory: a puts its factor back,
 * so that the fixes made next are held on that factor as on the twin's (linear mode: as
 * constraints), bit for bit. */
static void factor_then_fail(world *w, const twin_case *c)
{
    const unsigned xyz = FBF_AXIS_X | FBF_AXIS_Y | FBF_AXIS_Z;
    const double pull[3] = {0.1, 0.05, -0.08};
    long k;
    BOTH(w, fbf_body_fix(w->a, 11, 0), fbf_body_fix(w->b, 11, 0)); /* a freed axis: refactor */
    w->cancel.at = 1;
    ck_assert_int_eq(fbf_body_step(w->a, 2), FBF_E_CANCELLED);
    w->cancel.at = 0;
    for (k = 1; k <= 200; k++) {
        fbf_status st;
        w->alloc.fail_at = w->alloc.calls + k;
        st = fbf_body_refactor(w->a);
        w->alloc.fail_at = 0;
        if (st == FBF_OK) break;
        ck_assert_int_eq(st, FBF_E_NOMEM);
    }
    ck_assert_int_le(k, 200); /* the refactor succeeded in the end */
    ck_assert_int_eq(fbf_body_refactor(w->b), FBF_OK);
    compare(w, c, "after a failed refactor");
    BOTH(w, fbf_body_step(w->a, 1), fbf_body_step(w->b, 1));
    w->cancel.at = 1;
    BOTH(w, fbf_body_fix(w->a, 13, 0), fbf_body_fix(w->b, 13, 0));
    ck_assert_int_eq(fbf_body_step(w->a, 2), FBF_E_CANCELLED); /* factored, then failed */
    w->cancel.at = 0;
    BOTH(w, fbf_body_fix(w->a, 13, xyz), fbf_body_fix(w->b, 13, xyz)); /* the set as before */
    BOTH(w, fbf_body_fix(w->a, w->equator, xyz), fbf_body_fix(w->b, w->equator, xyz)); /* new */
    BOTH(w, fbf_body_set_force(w->a, 3, pull), fbf_body_set_force(w->b, 3, pull));
    BOTH(w, fbf_body_step(w->a, 2), fbf_body_step(w->b, 2));
    compare(w, c, "a new fix after a failed step that factored");
}

/* Twins on the 42-vertex sphere fixed at the top: a (failing now and then) and b. */
static void open_world(world *w, const twin_case *c)
{
    memset(w, 0, sizeof *w);
    w->allocator = test_allocator(&w->alloc);
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &w->m), FBF_OK);
    w->n = w->m.vertex_count;
    w->equator = equator_vertex(&w->m);
    w->a = make_body(w, c, 1);
    w->b = make_body(w, c, 0);
}

static void close_world(world *w)
{
    fbf_body_destroy(w->a);
    fbf_body_destroy(w->b);
    fbf_mesh_free(&w->m);
}

static void run_twins(const twin_case *c)
{
    world w;
    int round;
    if (!test_solver_or_skip(c->solver)) return;
    open_world(&w, c);
    if (c->tools) {
        add_tools(w.a, w.tool_ids);
        add_tools(w.b, w.tool_ids);
    }
    for (round = 1; round <= 3; round++) {
        const unsigned xyz = FBF_AXIS_X | FBF_AXIS_Y | FBF_AXIS_Z;
        load(&w, c, round);
        fail_each_way(&w, c, round);
        compare(&w, c, "after the failures");
        /* a new fix (linear mode: a constraint on the factor in hand), then a step of both */
        BOTH(&w, fbf_body_fix(w.a, 10 + round, xyz), fbf_body_fix(w.b, 10 + round, xyz));
        BOTH(&w, fbf_body_step(w.a, 2), fbf_body_step(w.b, 2));
        compare(&w, c, "a step after a new fix");
    }
    factor_then_fail(&w, c);
    close_world(&w);
}

/* A failed fbf_body_add_tool (each of its allocations in turn) leaves no trace: the twin's
 * next fix is a row on the factor for both (a body that had a tool would refactor). */
START_TEST(failed_add_tool_leaves_no_trace)
{
    const twin_case c = {FBF_SOLVER_BLOCK, FBF_MODE_LINEAR, 0};
    const double g[3] = {0.1, 0.0, -3.0}, f[3] = {0.1, 0.2, -0.3};
    fbf_tool_def plane = fbf_default_tool_def();
    world w;
    long k;
    int id, failures = 0;
    open_world(&w, &c);
    BOTH(&w, fbf_body_set_acceleration(w.a, g), fbf_body_set_acceleration(w.b, g));
    BOTH(&w, fbf_body_step(w.a, 2), fbf_body_step(w.b, 2));
    plane.position[2] = -5.0;
    for (k = 1; k <= 50; k++) {
        fbf_status st;
        fbf_step_stats sa, sb;
        w.alloc.fail_at = w.alloc.calls + k;
        st = fbf_body_add_tool(w.a, &plane, &id);
        w.alloc.fail_at = 0;
        if (st == FBF_OK) break;
        ck_assert_int_eq(st, FBF_E_NOMEM);
        failures++;
        BOTH(&w, fbf_body_fix(w.a, 20 + (int)k, FBF_AXIS_ALL),
             fbf_body_fix(w.b, 20 + (int)k, FBF_AXIS_ALL));
        BOTH(&w, fbf_body_set_force(w.a, 5, f), fbf_body_set_force(w.b, 5, f));
        BOTH(&w, fbf_body_step(w.a, 1), fbf_body_step(w.b, 1));
        ck_assert_int_eq(fbf_body_get_stats(w.a, &sa), FBF_OK);
        ck_assert_int_eq(fbf_body_get_stats(w.b, &sb), FBF_OK);
        ck_assert_int_eq(sa.refactorizations, sb.refactorizations);
        compare(&w, &c, "after a failed add_tool");
    }
    ck_assert_int_gt(failures, 0);
    ck_assert_int_lt(k, 50); /* it succeeded in the end */
    close_world(&w);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Calls on a body from inside its own callbacks are refused and change nothing (the audit of
 * 0.5.0: a support function that added a tool freed the tools under the step, a nested step
 * overwrote the outer one's snapshot).
 */

typedef struct reentry {
    fbf_body *b;
    int tool;          /* the tool whose support function this is */
    int calls, refused; /* calls made from the callback, and how many were refused as they must */
    int destroyed;     /* fbf_body_destroy was called from the callback (no effect) */
} reentry;

/* Every kind of call a host might make on the body from a callback; each must be refused. */
static void call_back_into(reentry *r)
{
    const double f[3] = {0.0, 0.0, -1.0}, q[4] = {0.0, 0.0, 0.0, 1.0};
    fbf_tool_def plane = fbf_default_tool_def();
    double out[3 * 42];
    fbf_body *copy = NULL;
    int id;
    const fbf_status st[] = {
        fbf_body_step(r->b, 1),
        fbf_body_refactor(r->b),
        fbf_body_set_force(r->b, 3, f),
        fbf_body_fix(r->b, 5, FBF_AXIS_ALL),
        fbf_body_set_acceleration(r->b, f),
        fbf_body_reset(r->b),
        fbf_body_add_tool(r->b, &plane, &id),
        fbf_body_remove_tool(r->b, r->tool),
        fbf_body_set_tool_pose(r->b, r->tool, f, q),
        fbf_body_clone(r->b, &copy),
        fbf_body_get_reactions(r->b, out),
    };
    int k;
    for (k = 0; k < (int)(sizeof st / sizeof st[0]); k++) {
        r->calls++;
        r->refused += st[k] == FBF_E_INVALID_ARGUMENT &&
                      strstr(fbf_body_get_last_error(r->b), "from inside one of the body's") != NULL;
    }
    ck_assert_ptr_null(copy);
    fbf_body_destroy(r->b); /* no effect: the step runs on */
    r->destroyed = 1;
}

static int progress_calling_back(int done, int total, void *user)
{
    (void)done, (void)total;
    call_back_into(user);
    return 0;
}

/* A ball of radius 0.5 as a support function that calls back into its body once. */
static void ball_calling_back(const double dir[3], double out[3], void *user)
{
    reentry *r = user;
    const double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    int k;
    for (k = 0; k < 3; k++) out[k] = len > 0.0 ? 0.5 * dir[k] / len : 0.0;
    if (r->b && r->calls == 0) call_back_into(r);
}

START_TEST(callbacks_cannot_call_back)
{
    const twin_case c = {FBF_SOLVER_BLOCK, FBF_MODE_LINEAR, 0};
    const double g[3] = {0.0, 0.0, -2.0}, below[3] = {0.0, 0.0, -1.2};
    const double q[4] = {0.0, 0.0, 0.0, 1.0};
    fbf_tool_def ball = fbf_default_tool_def(), same;
    reentry support, quiet; /* a's support function calls back, the twin's (quiet) never */
    world w;
    int id_a, id_b;
    memset(&support, 0, sizeof support);
    memset(&quiet, 0, sizeof quiet);
    open_world(&w, &c);
    /* a support-function ball just below the sphere: it presses when the body sags */
    ball.shape = FBF_TOOL_SUPPORT;
    ball.support = ball_calling_back;
    ball.support_user = &support;
    memcpy(ball.position, below, sizeof below);
    ck_assert_int_eq(fbf_body_add_tool(w.a, &ball, &id_a), FBF_OK); /* support.b NULL yet */
    same = ball;
    same.support_user = &quiet;
    ck_assert_int_eq(fbf_body_add_tool(w.b, &same, &id_b), FBF_OK);
    support.b = w.a, support.tool = id_a;
    BOTH(&w, fbf_body_set_acceleration(w.a, g), fbf_body_set_acceleration(w.b, g));
    BOTH(&w, fbf_body_set_tool_pose(w.a, id_a, below, q), fbf_body_set_tool_pose(w.b, id_b, below, q));
    ck_assert_int_eq(fbf_body_step(w.a, 2), FBF_OK); /* its support function calls back */
    ck_assert_int_eq(fbf_body_step(w.b, 2), FBF_OK);
    ck_assert_int_gt(support.calls, 0);
    ck_assert_int_eq(support.refused, support.calls);
    compare(&w, &c, "a step whose support function called back");
    close_world(&w);
}
END_TEST

/* The progress callback calls back after each increment: refused, and the step goes on. */
START_TEST(progress_cannot_call_back)
{
    const double g[3] = {0.0, 0.0, -2.0};
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *a = NULL, *b = NULL;
    reentry r;
    double xa[3 * 42], xb[3 * 42];
    memset(&r, 0, sizeof r);
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    def = test_sphere_def(&m, FBF_MODE_NONLINEAR);
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    def.progress = progress_calling_back;
    def.progress_user = &r;
    ck_assert_int_eq(fbf_body_create(&def, &a), FBF_OK);
    r.b = a, r.tool = 0;
    ck_assert_int_eq(test_fix_z_at_least(a, &m, 0.8), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, &m, 0.8), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(a, g), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    ck_assert_int_eq(fbf_body_step(a, 3), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 3), FBF_OK);
    ck_assert_int_eq(r.calls, 3 * 11);
    ck_assert_int_eq(r.refused, r.calls);
    ck_assert_int_eq(fbf_body_get_positions(a, xa), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(b, xb), FBF_OK);
    ck_assert(memcmp(xa, xb, sizeof xa) == 0);
    ck_assert(fbf_body_get_state_hash(a) == fbf_body_get_state_hash(b));
    fbf_body_destroy(a); /* now it goes */
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

static const fbf_solver solvers[] = {FBF_SOLVER_DENSE_LU, FBF_SOLVER_BLOCK, FBF_SOLVER_SPARSE,
                                     FBF_SOLVER_SPARSE_LU};

/* _i: solver i / 2, linear (even) or nonlinear (odd). */
START_TEST(failed_steps_leave_no_trace)
{
    const twin_case c = {solvers[_i / 2], _i % 2 ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR, 0};
    run_twins(&c);
}
END_TEST

START_TEST(failed_steps_leave_no_trace_with_tools)
{
    const twin_case c = {solvers[_i / 2], _i % 2 ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR, 1};
    run_twins(&c);
}
END_TEST

Suite *snapshot_suite(void)
{
    Suite *s = suite_create("snapshot");
    TCase *tc = tcase_create("twins");
    tcase_set_timeout(tc, 120);
    tcase_add_loop_test(tc, failed_steps_leave_no_trace, 0, 8);
    tcase_add_loop_test(tc, failed_steps_leave_no_trace_with_tools, 0, 8);
    tcase_add_test(tc, failed_add_tool_leaves_no_trace);
    tcase_add_test(tc, callbacks_cannot_call_back);
    tcase_add_test(tc, progress_cannot_call_back);
    suite_add_tcase(s, tc);
    return s;
}
