/* Issue 22, haptics: a tick's force against full steps at the same poses (a plate, where the
 * step is linear: to 1e-9; a tilted plate and the exact volume: second order), its continuity
 * while a probe slides over the surface and rows join and leave, no allocation in the ticks, a
 * device thread ticking while the frame thread syncs (make tsan), fbf_body_get_tool_force
 * against the contact forces, and the refusals. */
#include "helpers.h"
#include "suites.h"

#include "body.h" /* the column store's pins (src/columns.h) */

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const double identity_rot[4] = {0.0, 0.0, 0.0, 1.0};

/* The 642-vertex sphere of radius 1, linear mode, no gravity, the cap z >= 0.8 fixed, and a
 * plane (solid below z) or a sphere probe of radius r under it at height z. */
typedef struct rig {
    fbf_mesh mesh;
    fbf_body *body;
    int tool;
} rig;

static rig rig_new_capped(fbf_volume volume, fbf_tool_shape shape, double r, double z,
                          const fbf_allocator *allocator, size_t column_cache_bytes)
{
    rig g;
    fbf_body_def def;
    fbf_tool_def td = fbf_default_tool_def();
    char err[256] = "";
    fbf_status st;
    memset(&g, 0, sizeof g);
    ck_assert_int_eq(fbf_mesh_icosphere(3, 1.0, NULL, &g.mesh), FBF_OK);
    def = test_sphere_def(&g.mesh, FBF_MODE_LINEAR);
    def.density = 0.0;
    def.volume = volume;
    def.allocator = allocator;
    if (column_cache_bytes) def.column_cache_bytes = column_cache_bytes;
    st = fbf_body_create_ex(&def, &g.body, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "create: %s", err);
    ck_assert_int_eq(test_fix_z_at_least(g.body, &g.mesh, 0.8 - 1e-9), FBF_OK);
    td.shape = shape;
    td.radius = r;
    td.position[2] = z;
    ck_assert_int_eq(fbf_body_add_tool(g.body, &td, &g.tool), FBF_OK);
    return g;
}

static rig rig_new(fbf_volume volume, fbf_tool_shape shape, double r, double z,
                   const fbf_allocator *allocator)
{
    return rig_new_capped(volume, shape, r, z, allocator, 0);
}

static void rig_free(rig *g)
{
    fbf_body_destroy(g->body);
    fbf_mesh_free(&g->mesh);
}

static void step_to(rig *g, const double pos[3], const double rot[4])
{
    fbf_status st;
    ck_assert_int_eq(fbf_body_set_tool_pose(g->body, g->tool, pos, rot), FBF_OK);
    st = fbf_body_step(g->body, 1);
    ck_assert_msg(st == FBF_OK, "step: %s", fbf_body_last_error(g->body));
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static double diff3(const double a[3], const double b[3])
{
    const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return norm3(d);
}

static fbf_haptic *begin(rig *g)
{
    fbf_haptic *h = NULL;
    fbf_status st = fbf_body_haptic_begin(g->body, g->tool, &h);
    ck_assert_msg(st == FBF_OK, "begin: %s", fbf_body_last_error(g->body));
    return h;
}

/* A quaternion of angle a about x. */
static void about_x(double a, double q[4])
{
    q[0] = sin(0.5 * a), q[1] = 0.0, q[2] = 0.0, q[3] = cos(0.5 * a);
}

/* The largest relative difference between the tick's force at each pose and the full step's
 * there (a twin body synced at the same pose, stepped to each in turn: frictionless linear
 * contact has no history, so each step's answer is the pose's). */
static double tick_against_steps(fbf_volume volume, const double (*poses)[3], const double *tilt,
                                 int count, int set_changes, double *torque_error)
{
    const double start[3] = {0.0, 0.0, -0.75};
    rig a = rig_new(volume, FBF_TOOL_PLANE, 0.0, -1.2, NULL);
    rig b = rig_new(volume, FBF_TOOL_PLANE, 0.0, -1.2, NULL);
    fbf_haptic *h;
    double worst = 0.0;
    int i, sync_active = -1, joined = 0, left = 0;
    step_to(&a, start, identity_rot);
    step_to(&b, start, identity_rot);
    h = begin(&a);
    *torque_error = 0.0;
    for (i = 0; i < count; i++) {
        double f[3], t[3], fs[3], ts[3], q[4];
        fbf_haptic_info info;
        about_x(tilt[i], q);
        ck_assert_int_eq(fbf_haptic_force(h, poses[i], q, f, t), FBF_OK);
        ck_assert_int_eq(fbf_haptic_get_info(h, &info), FBF_OK);
        ck_assert_msg(info.exact && info.active >= 5, "pose %d: exact %d, %d active", i,
                      info.exact, info.active);
        if (i == 0) sync_active = info.active;
        joined += info.active > sync_active, left += info.active < sync_active;
        step_to(&b, poses[i], q);
        ck_assert_int_eq(fbf_body_get_tool_force(b.body, b.tool, fs, ts), FBF_OK);
        ck_assert_msg(fs[2] < 0.0, "pose %d: the plate is not pushed down (%g)", i, fs[2]);
        worst = fmax(worst, diff3(f, fs) / norm3(fs));
        *torque_error = fmax(*torque_error, diff3(t, ts) / (norm3(fs) * 1.0)); /* radius 1 */
    }
    ck_assert_msg(!set_changes || (joined && left), "rows did not join (%d) and leave (%d)",
                  joined, left);
    fbf_haptic_end(h);
    rig_free(&a);
    rig_free(&b);
    return worst;
}

/* A plate moved up and down and sideways (rows join when it rises by 0.025, 19 to 23, and
 * leave when it backs off by 0.08; sideways nothing changes): the tick is the full step's
 * contact problem, to rounding. */
START_TEST(tick_equals_the_full_step)
{
    const double poses[5][3] = {{0.0, 0.0, -0.75}, {0.0, 0.0, -0.725}, {0.0, 0.0, -0.83},
                                {0.3, -0.2, -0.75}, {0.0, 0.0, -0.72}};
    const double small[5][3] = {{0.0, 0.0, -0.75}, {0.0, 0.0, -0.73}, {0.0, 0.0, -0.78},
                                {0.3, -0.2, -0.75}, {0.0, 0.0, -0.72}};
    const double tilt[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
    const double tilted[2][3] = {{0.0, 0.0, -0.75}, {0.0, 0.0, -0.75}};
    const double angles[2] = {0.01, -0.02};
    double torque, worst = tick_against_steps(FBF_VOLUME_PAPER, poses, tilt, 5, 1, &torque);
    ck_assert_msg(worst <= 1e-9, "plate: tick vs step %.3g", worst);
    ck_assert_msg(torque <= 1e-9, "plate: torque tick vs step %.3g", torque);
    /* tilted by 0.01 and 0.02 rad: the rows keep the sync's directions, an error of the angle
     * times the motion it makes (measured 2.8e-4) */
    worst = tick_against_steps(FBF_VOLUME_PAPER, tilted, angles, 2, 0, &torque);
    ck_assert_msg(worst <= 1e-3, "tilted plate: tick vs step %.3g", worst);
    /* the exact volume's Newton: second order in the motion since the sync (measured 3.8e-3
     * for moves of 0.03, 3 % of the radius; 1.4e-2 for the 0.08 above) */
    worst = tick_against_steps(FBF_VOLUME_EXACT, small, tilt, 5, 0, &torque);
    ck_assert_msg(worst <= 1e-2, "exact volume: tick vs step %.3g", worst);
}
END_TEST

/* The probe's tick at (x, 0, z), its force's change from the last, and the rows that changed. */
static double tick_at(fbf_haptic *h, double x, double z, double f[3], int *changes)
{
    const double p[3] = {x, 0.0, z};
    double last[3];
    fbf_haptic_info info;
    memcpy(last, f, sizeof last);
    ck_assert_int_eq(fbf_haptic_force(h, p, NULL, f, NULL), FBF_OK);
    ck_assert_int_eq(fbf_haptic_get_info(h, &info), FBF_OK);
    ck_assert_msg(info.exact, "tick at x = %g not exact (%g inside)", x, info.penetration);
    *changes += info.changes;
    return diff3(f, last);
}

static void sync_ok(fbf_haptic *h, rig *g)
{
    fbf_status st = fbf_haptic_sync(h);
    ck_assert_msg(st == FBF_OK, "sync: %s", fbf_body_last_error(g->body));
}

/* A sphere probe (radius 0.3) indenting the bottom by 0.08 slides from x = -0.2 to 0.2 in
 * ticks of 0.001, with a sync every 10 ticks (a 1 kHz device, 100 Hz frames): the force never
 * jumps by more than the tick's step times the contact's stiffness (dF/dz of a poke at the
 * pole), neither within a model as rows join and leave nor when a sync hands over the next
 * model (measured: 0.23 and 0.26 of it, 12 rows joining or leaving); and after each sync the
 * tick at the synced pose is the body's force there (to 1e-5). */
START_TEST(force_is_continuous_while_sliding)
{
    const double z = -1.5 + 0.1, dx = 0.001, eps = 1e-4;
    rig g = rig_new(FBF_VOLUME_EXACT, FBF_TOOL_SPHERE, 0.5, z, NULL);
    fbf_haptic *h;
    double f[3] = {0.0, 0.0, 0.0}, f0[3], stiffness, worst_tick = 0.0, worst_sync = 0.0;
    int i, changes = 0;
    const double here[3] = {0.0, 0.0, z};
    step_to(&g, here, identity_rot);
    h = begin(&g);
    (void)tick_at(h, 0.0, z, f, &changes);
    memcpy(f0, f, sizeof f0);
    stiffness = tick_at(h, 0.0, z + eps, f, &changes) / eps;
    (void)tick_at(h, 0.0, z, f, &changes);
    ck_assert_msg(stiffness > 0.0 && f0[2] < 0.0, "the probe is not pushed (%g, k %g)", f0[2],
                  stiffness);
    for (i = 1; i <= 200; i++) { /* out to x = -0.2 */
        (void)tick_at(h, -dx * i, z, f, &changes);
        if (i % 10 == 0) sync_ok(h, &g);
    }
    changes = 0;
    for (i = 1; i <= 400; i++) {
        const double x = -0.2 + dx * i;
        worst_tick = fmax(worst_tick, tick_at(h, x, z, f, &changes) / (stiffness * dx));
        if (i % 10 == 0) { /* the frame: the next model, ticked again at the same pose */
            double fb[3];
            fbf_haptic_info info;
            int d;
            sync_ok(h, &g);
            worst_sync = fmax(worst_sync, tick_at(h, x, z, f, &changes) / (stiffness * dx));
            ck_assert_int_eq(fbf_haptic_get_info(h, &info), FBF_OK);
            for (d = 0; d < 3; d++) f[d] -= info.correction[d]; /* the new model's own */
            ck_assert_int_eq(fbf_body_get_tool_force(g.body, g.tool, fb, NULL), FBF_OK);
            /* the step's volume Newton slides the pushed vertices along their rows after the
             * contact solve, and their forces keep its normals (5e-6 rad measured); the tick
             * takes the tool's normals where they end */
            ck_assert_msg(diff3(fb, f) <= 1e-5 * norm3(fb), "x = %g: the tick %.12g, the step "
                          "%.12g", x, f[2], fb[2]);
        }
    }
    ck_assert_msg(changes >= 10, "only %d rows joined or left while sliding", changes);
    ck_assert_msg(worst_tick <= 1.0 && worst_sync <= 1.0,
                  "jumps of %.3g (ticks) and %.3g (syncs) times k dx", worst_tick, worst_sync);
    fbf_haptic_end(h);
    rig_free(&g);
}
END_TEST

/* After begin, ticks allocate nothing (the counting allocator of the body), also when rows
 * join and leave; and syncs at a steady pose allocate nothing either, with a column cache of
 * two vertices' blocks: the candidates' columns are pinned (an evicted column would be solved
 * again into a new block). */
START_TEST(ticks_do_not_allocate)
{
    test_alloc counts = {0};
    const fbf_allocator a = test_allocator(&counts);
    const double z = -1.5 + 0.1;
    rig g = rig_new_capped(FBF_VOLUME_EXACT, FBF_TOOL_SPHERE, 0.5, z, &a,
                           2 * 3 * (3 * 642 + 2) * sizeof(double));
    fbf_haptic *h;
    double f[3], t[3];
    long before;
    int i, changes = 0;
    const double here[3] = {0.0, 0.0, z};
    step_to(&g, here, identity_rot);
    h = begin(&g);
    before = counts.calls;
    for (i = 0; i < 2000; i++) {
        const double p[3] = {0.05 * sin(0.01 * i), 0.0, z - 0.02 + 0.02 * cos(0.013 * i)};
        fbf_haptic_info info;
        ck_assert_int_eq(fbf_haptic_force(h, p, identity_rot, f, t), FBF_OK);
        ck_assert_int_eq(fbf_haptic_get_info(h, &info), FBF_OK);
        changes += info.changes;
    }
    ck_assert_msg(counts.calls == before, "%ld allocations in 2000 ticks", counts.calls - before);
    ck_assert_msg(changes > 0, "no row joined or left in the ticks");
    sync_ok(h, &g); /* the first sync at this pose solves its new rows' columns */
    sync_ok(h, &g);
    before = counts.calls;
    for (i = 0; i < 3; i++) sync_ok(h, &g); /* the same pose: rows and columns known */
    ck_assert_msg(counts.calls == before, "%ld allocations in 3 steady syncs",
                  counts.calls - before);
    { /* the haptic pins its candidates' columns, and lets them go at the end */
        fbf_haptic_info info;
        int v, pinned = 0;
        ck_assert_int_eq(fbf_haptic_get_info(h, &info), FBF_OK);
        for (v = 1; v <= 642; v++)
            pinned += fbf__columns_pinned(&g.body->columns, FBF__PIN_HAPTIC, v);
        ck_assert_msg(pinned == info.candidates && pinned > 0, "%d pinned, %d candidates", pinned,
                      info.candidates);
        fbf_haptic_end(h);
        for (v = 1, pinned = 0; v <= 642; v++)
            pinned += fbf__columns_pinned(&g.body->columns, FBF__PIN_HAPTIC, v);
        ck_assert_int_eq(pinned, 0);
    }
    rig_free(&g);
    ck_assert_int_eq(counts.live, 0);
}
END_TEST

/* The device's thread. */
typedef struct device {
    fbf_haptic *h;
    double z;
    volatile int stop;
    long ticks;
    int failures;
    double lowest;
} device;

static void *device_loop(void *arg)
{
    device *d = arg;
    double f[3], t[3];
    long i;
    for (i = 0; __atomic_load_n(&d->stop, __ATOMIC_ACQUIRE) == 0; i++) {
        const double p[3] = {0.1 * sin(0.002 * (double)i), 0.0, d->z};
        if (fbf_haptic_force(d->h, p, NULL, f, t) != FBF_OK || !(f[2] <= 0.0)) d->failures++;
        d->lowest = fmin(d->lowest, f[2]);
    }
    d->ticks = i;
    return NULL;
}

/* A device thread ticks as fast as it can while this thread syncs 30 frames (make tsan runs
 * this case under ThreadSanitizer): every tick succeeds with a force pushing the probe down,
 * and the syncs step the body to the device's poses. */
START_TEST(device_thread_ticks_while_frames_sync)
{
    const double z = -1.5 + 0.1;
    rig g = rig_new(FBF_VOLUME_EXACT, FBF_TOOL_SPHERE, 0.5, z, NULL);
    device d;
    pthread_t thread;
    fbf_tool_contact c;
    int i;
    const double here[3] = {0.0, 0.0, z};
    step_to(&g, here, identity_rot);
    memset(&d, 0, sizeof d);
    d.h = begin(&g);
    d.z = z;
    ck_assert_int_eq(pthread_create(&thread, NULL, device_loop, &d), 0);
    for (i = 0; i < 30; i++) sync_ok(d.h, &g);
    __atomic_store_n(&d.stop, 1, __ATOMIC_RELEASE);
    ck_assert_int_eq(pthread_join(thread, NULL), 0);
    ck_assert_msg(d.failures == 0 && d.ticks > 30, "%d of %ld ticks failed", d.failures, d.ticks);
    ck_assert_int_eq(fbf_body_get_tool_contact(g.body, g.tool, &c), FBF_OK);
    ck_assert_msg(c.active_vertices > 0 && c.force[2] < 0.0, "the body is not pressed");
    fbf_haptic_end(d.h);
    rig_free(&g);
}
END_TEST

/* fbf_body_get_tool_force: the negated sum of the contact forces of the vertices the tool
 * pushes, and their torque about the tool's origin from the positions. */
START_TEST(tool_force_is_the_contact_forces)
{
    const double z = -1.5 + 0.1, at[3] = {0.05, -0.02, z};
    rig g = rig_new(FBF_VOLUME_EXACT, FBF_TOOL_SPHERE, 0.5, z, NULL);
    double f[3], t[3], sum[3] = {0.0, 0.0, 0.0}, torque[3] = {0.0, 0.0, 0.0};
    double *x = malloc(3 * 642 * sizeof *x), *fc = malloc(3 * 642 * sizeof *fc);
    int i;
    step_to(&g, at, identity_rot);
    ck_assert_int_eq(fbf_body_get_tool_force(g.body, g.tool, f, t), FBF_OK);
    ck_assert_int_eq(fbf_body_get_positions(g.body, x), FBF_OK);
    ck_assert_int_eq(fbf_body_get_contact_forces(g.body, fc), FBF_OK);
    for (i = 0; i < 642; i++) {
        const double *q = fc + 3 * i, r[3] = {x[3 * i] - at[0], x[3 * i + 1] - at[1],
                                               x[3 * i + 2] - at[2]};
        sum[0] -= q[0], sum[1] -= q[1], sum[2] -= q[2];
        torque[0] -= r[1] * q[2] - r[2] * q[1];
        torque[1] -= r[2] * q[0] - r[0] * q[2];
        torque[2] -= r[0] * q[1] - r[1] * q[0];
    }
    ck_assert_msg(f[2] < 0.0 && diff3(f, sum) <= 1e-14 * norm3(f), "force");
    ck_assert_msg(norm3(t) > 1e-6 * norm3(f) && diff3(t, torque) <= 1e-12 * norm3(f),
                  "torque (%g %g %g) vs (%g %g %g)", t[0], t[1], t[2], torque[0], torque[1],
                  torque[2]);
    ck_assert_int_eq(fbf_body_get_tool_force(g.body, g.tool, f, NULL), FBF_OK);
    ck_assert_int_eq(fbf_body_get_tool_force(g.body, g.tool + 1, f, t), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_tool_force(NULL, 0, f, t), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_get_tool_force(g.body, g.tool, NULL, t), FBF_E_INVALID_ARGUMENT);
    free(x);
    free(fc);
    rig_free(&g);
}
END_TEST

static void refused(fbf_body *b, int tool, fbf_status want, const char *words)
{
    fbf_haptic *h = (fbf_haptic *)(void *)&want; /* must come back NULL */
    fbf_status st = fbf_body_haptic_begin(b, tool, &h);
    ck_assert_msg(st == want && h == NULL, "begin: %s, want %s (%s)", fbf_status_string(st),
                  fbf_status_string(want), fbf_body_last_error(b));
    ck_assert_msg(strstr(fbf_body_last_error(b), words) != NULL, "message: %s",
                  fbf_body_last_error(b));
}

/* What begin refuses, and bad poses: a status, a message, nothing changed. */
START_TEST(refusals)
{
    const double z = -1.5 + 0.1, here[3] = {0.0, 0.0, z};
    rig g = rig_new(FBF_VOLUME_EXACT, FBF_TOOL_SPHERE, 0.5, z, NULL);
    fbf_tool_def stick = fbf_default_tool_def();
    fbf_haptic *h;
    double f[3] = {7.0, 7.0, 7.0}, t[3];
    const double nan_pos[3] = {0.0, NAN, z}, bad_rot[4] = {0.0, 0.0, 0.0, 2.0};
    double before[3];
    int sticky;
    step_to(&g, here, identity_rot);
    refused(g.body, g.tool + 5, FBF_E_INVALID_ARGUMENT, "does not exist");
    stick.friction = FBF_FRICTION_STICK;
    stick.position[2] = -5.0;
    ck_assert_int_eq(fbf_body_add_tool(g.body, &stick, &sticky), FBF_OK);
    refused(g.body, sticky, FBF_E_UNSUPPORTED, "frictionless");
    ck_assert_int_eq(fbf_body_haptic_begin(g.body, g.tool, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_haptic_begin(NULL, 0, &h), FBF_E_INVALID_ARGUMENT);
    h = begin(&g);
    ck_assert_int_eq(fbf_body_get_tool_force(g.body, g.tool, before, NULL), FBF_OK);
    ck_assert_int_eq(fbf_haptic_force(h, nan_pos, NULL, f, t), FBF_E_NOT_FINITE);
    ck_assert_int_eq(fbf_haptic_force(h, here, bad_rot, f, t), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_haptic_force(h, NULL, NULL, f, t), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_haptic_force(h, here, NULL, NULL, t), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_haptic_force(NULL, here, NULL, f, t), FBF_E_INVALID_ARGUMENT);
    ck_assert_msg(f[0] == 7.0 && f[1] == 7.0 && f[2] == 7.0, "force written on a refusal");
    ck_assert_int_eq(fbf_haptic_sync(NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_haptic_get_info(h, NULL), FBF_E_INVALID_ARGUMENT);
    sync_ok(h, &g); /* the refused poses were not kept: the tool stays where it was */
    ck_assert_int_eq(fbf_body_get_tool_force(g.body, g.tool, f, t), FBF_OK);
    ck_assert_msg(fabs(f[2] / before[2] - 1.0) <= 1e-4, "a refused pose moved the tool: %g, "
                  "was %g", f[2], before[2]);
    ck_assert_int_eq(fbf_body_remove_tool(g.body, g.tool), FBF_OK);
    ck_assert_int_eq(fbf_haptic_sync(h), FBF_E_INVALID_ARGUMENT);
    fbf_haptic_end(h);
    fbf_haptic_end(NULL);
    rig_free(&g);
    { /* nonlinear mode; a body only the tools hold */
        fbf_mesh m;
        fbf_body_def def;
        fbf_body *b;
        fbf_tool_def td = fbf_default_tool_def();
        int id;
        ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
        def = test_sphere_def(&m, FBF_MODE_NONLINEAR);
        ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
        ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
        refused(b, id, FBF_E_UNSUPPORTED, "linear mode");
        fbf_body_destroy(b);
        def = test_sphere_def(&m, FBF_MODE_LINEAR);
        ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
        ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
        refused(b, id, FBF_E_UNSUPPORTED, "no vertex is fixed in x");
        fbf_body_destroy(b);
        fbf_mesh_free(&m);
    }
}
END_TEST

/* A hull (a cube of half-width 2, its top face at the plate's height) presses as the plate:
 * its ticks measure the rows' tangent planes carried with the tool (libccd's queries are not
 * made in a tick), which on a face are the face: the same forces as the plate's ticks. */
START_TEST(hull_ticks_as_the_plate)
{
    static const double corners[8][3] = {{-2, -2, -2}, {2, -2, -2}, {-2, 2, -2}, {2, 2, -2},
                                         {-2, -2, 2},  {2, -2, 2},  {-2, 2, 2},  {2, 2, 2}};
    const double at[3] = {0.0, 0.0, -0.75}, hull_at[3] = {0.0, 0.0, -2.75};
    rig plate = rig_new(FBF_VOLUME_PAPER, FBF_TOOL_PLANE, 0.0, -1.2, NULL);
    rig hull = rig_new(FBF_VOLUME_PAPER, FBF_TOOL_PLANE, 0.0, -9.0, NULL);
    fbf_tool_def td = fbf_default_tool_def();
    fbf_haptic *hp, *hh;
    int id, i;
    td.shape = FBF_TOOL_HULL;
    td.points = &corners[0][0];
    td.point_count = 8;
    td.position[2] = -3.2;
    ck_assert_int_eq(fbf_body_remove_tool(hull.body, hull.tool), FBF_OK);
    ck_assert_int_eq(fbf_body_add_tool(hull.body, &td, &id), FBF_OK);
    hull.tool = id;
    step_to(&plate, at, identity_rot);
    step_to(&hull, hull_at, identity_rot);
    hp = begin(&plate);
    hh = begin(&hull);
    for (i = 0; i < 4; i++) {
        const double dz = 0.01 * (i - 1), dx = 0.05 * i;
        const double p[3] = {dx, 0.0, at[2] + dz}, q[3] = {dx, 0.0, hull_at[2] + dz};
        double fp[3], fh[3];
        ck_assert_int_eq(fbf_haptic_force(hp, p, NULL, fp, NULL), FBF_OK);
        ck_assert_int_eq(fbf_haptic_force(hh, q, NULL, fh, NULL), FBF_OK);
        ck_assert_msg(fp[2] < 0.0 && diff3(fp, fh) <= 1e-6 * norm3(fp),
                      "pose %d: plate %.12g, hull %.12g", i, fp[2], fh[2]);
    }
    fbf_haptic_end(hp);
    fbf_haptic_end(hh);
    rig_free(&plate);
    rig_free(&hull);
}
END_TEST

/* Poses from a fixed pseudo-random sequence with specials among them (NaN, infinities, 1e300,
 * quaternions that are not unit, the probe far inside the body): every tick answers with a
 * status, a refused one writes nothing, an accepted one a finite force; every sync answers with
 * a status and a message when it fails, and the ticks go on after it. */
START_TEST(any_pose_gets_an_answer)
{
    const double z = -1.5 + 0.1, here[3] = {0.0, 0.0, z};
    const double specials[6] = {NAN, INFINITY, -INFINITY, 1e300, -1e300, 0.0};
    rig g = rig_new(FBF_VOLUME_EXACT, FBF_TOOL_SPHERE, 0.5, z, NULL);
    fbf_haptic *h;
    unsigned long seed = 12345;
    int i, ok = 0, refused = 0, failed_syncs = 0;
    step_to(&g, here, identity_rot);
    h = begin(&g);
    for (i = 0; i < 600; i++) {
        double p[3], q[4], f[3] = {7.0, 7.0, 7.0}, t[3];
        int d, special;
        fbf_status st;
        for (d = 0; d < 3; d++) {
            seed = seed * 6364136223846793005ul + 1442695040888963407ul;
            p[d] = here[d] + 0.6 * ((double)(seed >> 33) / 2147483648.0 - 0.5);
        }
        special = (int)((seed >> 20) % 40);
        if (special < 6) p[special % 3] = specials[special];
        for (d = 0; d < 4; d++) q[d] = d == 3 ? 1.0 : 0.0;
        if (special == 7) q[3] = 1.5;
        st = fbf_haptic_force(h, p, special == 8 ? NULL : q, f, special == 9 ? NULL : t);
        if (st == FBF_OK) {
            ck_assert_msg(finite3(f), "tick %d: a force that is not finite", i);
            ok++;
        } else {
            ck_assert_msg(st == FBF_E_NOT_FINITE || st == FBF_E_INVALID_ARGUMENT,
                          "tick %d: %s", i, fbf_status_string(st));
            ck_assert_msg(f[0] == 7.0 && f[1] == 7.0 && f[2] == 7.0, "a refused tick wrote");
            refused++;
        }
        if (i % 25 == 24) {
            st = fbf_haptic_sync(h);
            if (st != FBF_OK) {
                ck_assert_msg(fbf_body_last_error(g.body)[0] != '\0', "sync %s without a "
                              "message", fbf_status_string(st));
                failed_syncs++;
            }
        }
    }
    ck_assert_msg(ok > 300 && refused > 10, "%d ticks answered, %d refused", ok, refused);
    (void)failed_syncs;
    fbf_haptic_end(h);
    rig_free(&g);
}
END_TEST

Suite *haptic_suite(void)
{
    Suite *s = suite_create("haptic");
    TCase *tc = tcase_create("ticks");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, tick_equals_the_full_step);
    tcase_add_test(tc, force_is_continuous_while_sliding);
    tcase_add_test(tc, ticks_do_not_allocate);
    tcase_add_test(tc, tool_force_is_the_contact_forces);
    tcase_add_test(tc, refusals);
    tcase_add_test(tc, any_pose_gets_an_answer);
    tcase_add_test(tc, hull_ticks_as_the_plate);
    suite_add_tcase(s, tc);
    tc = tcase_create("threads"); /* make tsan */
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, device_thread_ticks_while_frames_sync);
    suite_add_tcase(s, tc);
    return s;
}
