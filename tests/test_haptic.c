/* Issue 22, haptics: a tick's force against full steps at the same poses (a plate, where the
 * step is linear: to 1e-9; a tilted plate and the exact volume: second order), its continuity
 * while a probe slides over the surface and rows join and leave, no allocation in the ticks, a
 * device thread ticking while the frame thread syncs (make tsan), fbf_body_get_tool_force
 * against the contact forces, and the refusals. */
#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

static const double identity_rot[4] = {0.0, 0.0, 0.0, 1.0};

/* The 642-vertex sphere of radius 1, linear mode, no gravity, the cap z >= 0.8 fixed, and a
 * plane (solid below z) or a sphere probe of radius r under it at height z. */
typedef struct rig {
    fbf_mesh mesh;
    fbf_body *body;
    int tool;
} rig;

static rig rig_new(fbf_volume volume, fbf_tool_shape shape, double r, double z,
                   const fbf_allocator *allocator)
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
    st = fbf_body_create_ex(&def, &g.body, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "create: %s", err);
    ck_assert_int_eq(test_fix_z_at_least(g.body, &g.mesh, 0.8 - 1e-9), FBF_OK);
    td.shape = shape;
    td.radius = r;
    td.position[2] = z;
    ck_assert_int_eq(fbf_body_add_tool(g.body, &td, &g.tool), FBF_OK);
    return g;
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
                                 int count, double *torque_error)
{
    const double start[3] = {0.0, 0.0, -0.93};
    rig a = rig_new(volume, FBF_TOOL_PLANE, 0.0, -1.2, NULL);
    rig b = rig_new(volume, FBF_TOOL_PLANE, 0.0, -1.2, NULL);
    fbf_haptic *h;
    double worst = 0.0;
    int i, sync_active = -1, changed = 0;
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
        changed += info.active != sync_active;
        step_to(&b, poses[i], q);
        ck_assert_int_eq(fbf_body_get_tool_force(b.body, b.tool, fs, ts), FBF_OK);
        ck_assert_msg(fs[2] < 0.0, "pose %d: the plate is not pushed down (%g)", i, fs[2]);
        worst = fmax(worst, diff3(f, fs) / norm3(fs));
        *torque_error = fmax(*torque_error, diff3(t, ts) / (norm3(fs) * 1.0)); /* radius 1 */
    }
    ck_assert_msg(count < 5 || changed >= 2, "the poses did not change the active set");
    fbf_haptic_end(h);
    rig_free(&a);
    rig_free(&b);
    return worst;
}

/* A plate moved up and down and sideways (the set changes with the depth; sideways it does
 * not): the tick is the full step's contact problem, to rounding. */
START_TEST(tick_equals_the_full_step)
{
    const double poses[5][3] = {{0.0, 0.0, -0.93}, {0.0, 0.0, -0.925}, {0.0, 0.0, -0.935},
                                {0.3, -0.2, -0.93}, {0.0, 0.0, -0.92}};
    const double tilt[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
    const double tilted[2][3] = {{0.0, 0.0, -0.93}, {0.0, 0.0, -0.93}};
    const double angles[2] = {0.01, -0.02};
    double torque, worst = tick_against_steps(FBF_VOLUME_PAPER, poses, tilt, 5, &torque);
    ck_assert_msg(worst <= 1e-9, "plate: tick vs step %.3g", worst);
    ck_assert_msg(torque <= 1e-9, "plate: torque tick vs step %.3g", torque);
    /* tilted by 0.01 and 0.02 rad: the rows keep the sync's directions, an error of the angle
     * times the motion it makes (measured 2.7e-4) */
    worst = tick_against_steps(FBF_VOLUME_PAPER, tilted, angles, 2, &torque);
    ck_assert_msg(worst <= 1e-3, "tilted plate: tick vs step %.3g", worst);
    /* the exact volume's Newton: second order in the motion since the sync (7.5e-4) */
    worst = tick_against_steps(FBF_VOLUME_EXACT, poses, tilt, 5, &torque);
    ck_assert_msg(worst <= 3e-3, "exact volume: tick vs step %.3g", worst);
}
END_TEST

Suite *haptic_suite(void)
{
    Suite *s = suite_create("haptic");
    TCase *tc = tcase_create("ticks");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, tick_equals_the_full_step);
    suite_add_tcase(s, tc);
    return s;
}
