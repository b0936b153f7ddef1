/* Embedding: what a host program relies on beyond the numbers. Every allocation goes through the
 * body's allocator and any one of them may fail without a leak or a change; distinct bodies run
 * in distinct threads as they do alone; runs are bit-for-bit repeatable; the def's defaults. */
#define _POSIX_C_SOURCE 200809L

#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

enum { SPHERE_N = 162 };

static void sphere_mesh(fbf_mesh *m)
{
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, m), FBF_OK);
    ck_assert_int_eq(m->vertex_count, SPHERE_N);
}

/* icosphere(1), 42 vertices: for the loops that step many times (a dense LU of 127 unknowns). */
static void small_sphere_mesh(fbf_mesh *m)
{
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, m), FBF_OK);
    ck_assert_int_le(m->vertex_count, SPHERE_N);
}

static fbf_body_def sphere_def(const fbf_mesh *m, fbf_mode mode, const fbf_allocator *a)
{
    fbf_body_def def = test_sphere_def(m, mode);
    def.allocator = a;
    return def;
}

/* Fixes the cap z >= 0.8 (as tests/test_body.c's sphere_body). No ck_assert: threads use it. */
static fbf_status fix_cap(fbf_body *b, const fbf_mesh *m)
{
    return test_fix_z_at_least(b, m, 0.8 - 1e-9);
}

static int lowest_vertex(const fbf_mesh *m)
{
    int i, low = 0;
    for (i = 1; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] < m->positions[3 * low + 2]) low = i;
    return low;
}

/* ---------------------------------------------------------------------------------------------
 * Allocation failures.
 */

/* The sequence "create, fix the cap, gravity, step(2)". Stages: 1 create, 2 fix, 3 gravity,
 * 4 step. Returns the status of the first call that fails (FBF_OK if none) and its stage in
 * *stage; calls_after[s] is state->calls after stage s. The body (or NULL) is left in *out. */
static fbf_status sequence(const fbf_mesh *m, const fbf_allocator *a, const test_alloc *state,
                           fbf_body **out, int *stage, long calls_after[5], char *err,
                           size_t size)
{
    const double g[3] = {0, 0, -10};
    fbf_status st;
    *out = NULL;
    *stage = 1;
    {
        fbf_body_def def = sphere_def(m, FBF_MODE_LINEAR, a);
        st = fbf_body_create_ex(&def, out, err, size);
    }
    calls_after[1] = state->calls;
    if (st != FBF_OK) return st;
    *stage = 2;
    st = fix_cap(*out, m);
    calls_after[2] = state->calls;
    if (st != FBF_OK) return st;
    *stage = 3;
    st = fbf_body_set_acceleration(*out, g);
    calls_after[3] = state->calls;
    if (st != FBF_OK) return st;
    *stage = 4;
    st = fbf_body_step(*out, 2);
    calls_after[4] = state->calls;
    return st;
}

/* What allocation_failures keeps over the runs of the sequence on *m: the run with no failure
 * (calls after each stage, final and rest positions) and counts of the failing runs. */
typedef struct sequence_case {
    const fbf_mesh *m;
    long ref_calls[5];
    double ref[3 * SPHERE_N], rest[3 * SPHERE_N];
    int failures_in_create, failures_in_step, silent_count;
    char silent[320];
} sequence_case;

/* One run of the sequence, the body destroyed at the end. With no failure it sets the reference;
 * with allocation k failing, the call that made it fails, every call before it succeeded, a
 * failed create leaves no body and a failed step leaves the body at rest, stepping as the
 * reference does once memory is back. */
static fbf_status sequence_case_run(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    sequence_case *c = ctx;
    const long k = state->fail_at;
    long calls[5];
    double pos[3 * SPHERE_N];
    char err[256];
    fbf_body *b;
    int stage;
    const fbf_status st = sequence(c->m, a, state, &b, &stage, k ? calls : c->ref_calls, err,
                                   sizeof err);
    if (k == 0) {
        /* Without a failure: counts every allocation, all of them through the body's allocator. */
        ck_assert_int_eq(st, FBF_OK);
        ck_assert_int_eq(stage, 4);
        ck_assert_int_gt(c->ref_calls[1], 0);
        /* fix and set_acceleration do not allocate; the step does (the matrix at least) */
        ck_assert_int_eq(c->ref_calls[2], c->ref_calls[1]);
        ck_assert_int_eq(c->ref_calls[3], c->ref_calls[1]);
        ck_assert_int_gt(c->ref_calls[4], c->ref_calls[3]);
        fbf_body_get_positions(b, c->ref);
        fbf_body_get_rest_positions(b, c->rest);
        ck_assert(memcmp(c->rest, c->m->positions, sizeof c->rest) == 0);
        ck_assert_int_gt(state->live, 0);
        fbf_body_destroy(b);
        return st;
    }
    ck_assert_msg(st == FBF_E_NOMEM, "allocation %ld of %ld failed: status %d (%s) at stage %d", k,
                  c->ref_calls[4], (int)st, err, stage);
    /* The call that made allocation k fails; every call before it succeeded. */
    ck_assert_msg(calls[stage] >= k && (stage == 1 || calls[stage - 1] < k),
                  "allocation %ld failed but stage %d failed", k, stage);
    if (stage == 1) {
        c->failures_in_create++;
        ck_assert_ptr_null(b);
        if (!strstr(err, "memory") && c->silent_count++ == 0) /* reported after the loop */
            snprintf(c->silent, sizeof c->silent, "allocation %ld: message \"%s\"", k, err);
    } else {
        ck_assert_int_eq(stage, 4);
        c->failures_in_step++;
        ck_assert_ptr_nonnull(b);
        ck_assert_msg(strstr(fbf_body_last_error(b), "memory") != NULL, "step: \"%s\"",
                      fbf_body_last_error(b));
        fbf_body_get_positions(b, pos);
        ck_assert_msg(memcmp(pos, c->rest, sizeof pos) == 0,
                      "allocation %ld: positions moved by a failed step", k);
        ck_assert_double_eq(fbf_body_pressure(b), 0.0);
        /* The allocator no longer fails: the same step now gives the reference result. */
        ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
        fbf_body_get_positions(b, pos);
        ck_assert_msg(memcmp(pos, c->ref, sizeof pos) == 0,
                      "allocation %ld: the step after a failed one differs", k);
    }
    fbf_body_destroy(b);
    return st;
}

START_TEST(allocation_failures)
{
    fbf_mesh m;
    sequence_case c;
    long total;

    sphere_mesh(&m);
    memset(&c, 0, sizeof c);
    c.m = &m;
    total = for_each_failing_allocation(sequence_case_run, &c, 1000);
    ck_assert_int_eq(total, c.ref_calls[4]);
    ck_assert_int_eq(c.failures_in_create, c.ref_calls[1]);
    ck_assert_int_eq(c.failures_in_step, total - c.ref_calls[3]);
    ck_assert_msg(c.silent_count == 0,
                  "%d of %d failed creates do not say they ran out of memory; first: %s",
                  c.silent_count, c.failures_in_create, c.silent);
    fbf_mesh_free(&m);
}
END_TEST

/* An allocator that fails every call from number fail_from on (0: never), counting into a
 * test_alloc through test_allocator: memory that stays short, not a single failure. */
typedef struct lasting {
    test_alloc state;
    fbf_allocator inner;
    long fail_from;
} lasting;

static void *lasting_alloc(size_t size, void *user)
{
    lasting *l = user;
    if (l->fail_from > 0 && l->state.calls + 1 >= l->fail_from) {
        l->state.calls++;
        return NULL;
    }
    return l->inner.alloc(size, l->inner.user);
}

static void lasting_free(void *ptr, void *user)
{
    lasting *l = user;
    l->inner.free(ptr, l->inner.user);
}

/* A body stepped `pre` times (0 or 1), then stepped again with memory short from the k-th
 * allocation of that step on: the step fails and the body reads back exactly as before it
 * (positions, pressure, volume, vertex areas); with memory back the step gives what an
 * undisturbed twin gives. Both modes, on icosphere(1). */
static void prepare(fbf_body *b, const fbf_mesh *m, int pre)
{
    const double g1[3] = {0, 0, -4}, g2[3] = {0.5, 0, -8};
    ck_assert_int_eq(fix_cap(b, m), FBF_OK);
    if (pre) {
        ck_assert_int_eq(fbf_body_set_acceleration(b, g1), FBF_OK);
        ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    }
    ck_assert_int_eq(fbf_body_set_acceleration(b, g2), FBF_OK);
}

/* Problems collected over a loop, so that one does not hide the checks of the others. */
typedef struct problems {
    int count;
    char first[256];
} problems;

static void note(problems *p, const char *what, int run, long k)
{
    if (p->count++ == 0) snprintf(p->first, sizeof p->first, "run %d, k %ld: %s", run, k, what);
}

START_TEST(allocation_failures_that_last)
{
    problems p = {0, ""};
    fbf_mesh m;
    lasting l;
    fbf_allocator a;
    fbf_body *b, *twin;
    double pos0[3 * SPHERE_N], pos1[3 * SPHERE_N], area0[3 * SPHERE_N], area1[3 * SPHERE_N];
    double v0, v1, q0, q1;
    long step_calls, k, start, tried = 0;
    fbf_body_def def;
    size_t bytes;
    int run;

    small_sphere_mesh(&m);
    bytes = 3 * (size_t)m.vertex_count * sizeof(double);
    a.alloc = lasting_alloc;
    a.free = lasting_free;
    a.user = &l;
    for (run = 0; run < 4; run++) {
        const fbf_mode mode = run & 1 ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR;
        const int pre = run >> 1;
        memset(&l, 0, sizeof l);
        l.inner = test_allocator(&l.state);
        def = sphere_def(&m, mode, NULL);
        ck_assert_int_eq(fbf_body_create(&def, &twin), FBF_OK);
        prepare(twin, &m, pre);
        ck_assert_int_eq(fbf_body_step(twin, 2), FBF_OK);
        /* How many allocations the step makes. */
        def = sphere_def(&m, mode, &a);
        ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
        prepare(b, &m, pre);
        start = l.state.calls;
        ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
        step_calls = l.state.calls - start;
        fbf_body_destroy(b);
        ck_assert_int_eq(l.state.live, 0);

        for (k = 1; k <= step_calls; k++, tried++) {
            memset(&l.state, 0, sizeof l.state);
            l.fail_from = 0;
            ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
            prepare(b, &m, pre);
            fbf_body_get_positions(b, pos0);
            fbf_body_get_vertex_areas(b, area0);
            v0 = fbf_body_volume(b);
            q0 = fbf_body_pressure(b);
            l.fail_from = l.state.calls + k;
            ck_assert_int_eq(fbf_body_step(b, 2), FBF_E_NOMEM);
            fbf_body_get_positions(b, pos1);
            fbf_body_get_vertex_areas(b, area1);
            v1 = fbf_body_volume(b);
            q1 = fbf_body_pressure(b);
            ck_assert_msg(memcmp(pos0, pos1, bytes) == 0, "run %d, k %ld: positions", run,
                          k);
            if (memcmp(area0, area1, bytes) != 0) note(&p, "vertex areas changed", run, k);
            ck_assert_msg(memcmp(&v0, &v1, sizeof v0) == 0, "run %d, k %ld: volume", run, k);
            ck_assert_msg(memcmp(&q0, &q1, sizeof q0) == 0, "run %d, k %ld: pressure", run, k);
            l.fail_from = 0;
            ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
            fbf_body_get_positions(b, pos1);
            fbf_body_get_positions(twin, pos0);
            q0 = fbf_body_pressure(twin);
            q1 = fbf_body_pressure(b);
            if (memcmp(pos0, pos1, bytes) != 0 || memcmp(&q0, &q1, sizeof q0) != 0)
                note(&p, "the next step differs from the twin's", run, k);
            fbf_body_destroy(b);
            ck_assert_int_eq(l.state.live, 0);
        }
        fbf_body_destroy(twin);
    }
    ck_assert_int_gt(tried, 0); /* the first step allocates its matrix at least */
    ck_assert_msg(p.count == 0, "%d of %ld failed steps: first %s", p.count, tried, p.first);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Threads and determinism.
 */

/* One run of the sphere: load 0 is gravity -10 in linear mode over 4 increments, load 1 a force
 * on the lowest vertex with a sideways gravity in nonlinear mode over 2. Its own allocator. */
typedef struct job {
    const fbf_mesh *m;
    int load;
    fbf_status st;
    double pos[3 * SPHERE_N];
    double pressure;
    test_alloc state;
    fbf_allocator allocator;
    long live_after;
} job;

static fbf_status run_job(job *j)
{
    fbf_body_def def;
    fbf_body *b = NULL;
    fbf_status st;
    memset(&j->state, 0, sizeof j->state);
    j->allocator = test_allocator(&j->state);
    def = sphere_def(j->m, j->load ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR, &j->allocator);
    st = fbf_body_create(&def, &b);
    if (st == FBF_OK) st = fix_cap(b, j->m);
    if (st == FBF_OK && j->load == 0) {
        const double g[3] = {0, 0, -10};
        st = fbf_body_set_acceleration(b, g);
        if (st == FBF_OK) st = fbf_body_step(b, 4);
    } else if (st == FBF_OK) {
        const double g[3] = {-1, 0, -2}, f[3] = {0.3, -0.2, -1.5};
        st = fbf_body_set_acceleration(b, g);
        if (st == FBF_OK) st = fbf_body_set_force(b, lowest_vertex(j->m), f);
        if (st == FBF_OK) st = fbf_body_step(b, 2);
    }
    if (st == FBF_OK) st = fbf_body_get_positions(b, j->pos);
    if (st == FBF_OK) j->pressure = fbf_body_pressure(b);
    fbf_body_destroy(b);
    j->live_after = j->state.live;
    return st;
}

static void *job_thread(void *arg)
{
    job *j = arg;
    j->st = run_job(j);
    return NULL;
}

static void same_result(const job *x, const job *y)
{
    ck_assert_int_eq(x->st, FBF_OK);
    ck_assert_int_eq(y->st, FBF_OK);
    ck_assert_msg(memcmp(x->pos, y->pos, sizeof x->pos) == 0, "load %d: positions differ", x->load);
    ck_assert_msg(memcmp(&x->pressure, &y->pressure, sizeof x->pressure) == 0,
                  "load %d: pressure %.17g vs %.17g", x->load, x->pressure, y->pressure);
    ck_assert_int_eq(x->live_after, 0);
    ck_assert_int_eq(y->live_after, 0);
}

START_TEST(two_bodies_in_two_threads)
{
    static job serial[2], concurrent[2];
    fbf_mesh m;
    pthread_t th[2];
    int i;
    sphere_mesh(&m);
    for (i = 0; i < 2; i++) {
        serial[i].m = &m;
        serial[i].load = i;
        serial[i].st = run_job(&serial[i]);
        ck_assert_int_eq(serial[i].st, FBF_OK);
    }
    /* The two loads give different shapes (so that a mix-up would show). */
    ck_assert(memcmp(serial[0].pos, serial[1].pos, sizeof serial[0].pos) != 0);
    for (i = 0; i < 2; i++) {
        concurrent[i].m = &m;
        concurrent[i].load = i;
        concurrent[i].st = FBF_E_UNSUPPORTED;
    }
    for (i = 0; i < 2; i++)
        ck_assert_int_eq(pthread_create(&th[i], NULL, job_thread, &concurrent[i]), 0);
    for (i = 0; i < 2; i++) ck_assert_int_eq(pthread_join(th[i], NULL), 0);
    for (i = 0; i < 2; i++) same_result(&serial[i], &concurrent[i]);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(same_inputs_same_bits)
{
    static job first[2], second[2];
    fbf_mesh m;
    int i;
    sphere_mesh(&m);
    for (i = 0; i < 2; i++) {
        first[i].m = second[i].m = &m;
        first[i].load = second[i].load = i;
        first[i].st = run_job(&first[i]);
        second[i].st = run_job(&second[i]);
        same_result(&first[i], &second[i]);
    }
    fbf_mesh_free(&m);
}
END_TEST

/* Reset and re-step repeats the same bits (in linear mode, from the same factors). */
START_TEST(reset_repeats_a_fresh_body)
{
    const double g[3] = {0, 0, -10};
    double p1[3 * SPHERE_N], p2[3 * SPHERE_N];
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b;
    double q1, q2;
    sphere_mesh(&m);
    def = sphere_def(&m, FBF_MODE_LINEAR, NULL);
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(fix_cap(b, &m), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
    fbf_body_get_positions(b, p1);
    q1 = fbf_body_pressure(b);
    ck_assert_int_eq(fbf_body_reset(b), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 2), FBF_OK);
    fbf_body_get_positions(b, p2);
    q2 = fbf_body_pressure(b);
    ck_assert(memcmp(p1, p2, sizeof p1) == 0);
    ck_assert(memcmp(&q1, &q2, sizeof q1) == 0);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The def's defaults.
 */
START_TEST(default_def)
{
    fbf_body_def def = fbf_default_body_def();
    ck_assert_double_eq(def.young[0], 1.0);
    ck_assert_double_eq(def.young[1], 1.0);
    ck_assert_double_eq(def.young[2], 1.0);
    ck_assert_double_eq(def.surface_tension, 0.0);
    ck_assert_double_eq(def.density, 1.0);
    ck_assert_int_eq(def.mode, FBF_MODE_LINEAR);
    ck_assert_ptr_null(def.allocator);
    ck_assert_double_eq(def.fixed_stiffness, 1e9);
    ck_assert(def.young_law == NULL);
    ck_assert_ptr_null(def.young_law_user);
    ck_assert_int_eq(def.vertex_count, 0);
    ck_assert_ptr_null(def.positions);
    ck_assert_int_eq(def.triangle_count, 0);
    ck_assert_ptr_null(def.triangles);
    ck_assert_uint_eq(def.struct_size, sizeof def);
    ck_assert_int_eq(def.header_version, FBF_VERSION_NUMBER);
}
END_TEST

Suite *embed_suite(void)
{
    Suite *s = suite_create("embed");
    TCase *t = tcase_create("embed");
    tcase_add_test(t, allocation_failures);
    tcase_add_test(t, allocation_failures_that_last);
    tcase_add_test(t, two_bodies_in_two_threads);
    tcase_add_test(t, same_inputs_same_bits);
    tcase_add_test(t, reset_repeats_a_fresh_body);
    tcase_add_test(t, default_def);
    tcase_set_timeout(t, 120);
    suite_add_tcase(s, t);
    return s;
}
