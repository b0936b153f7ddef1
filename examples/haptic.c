/* A haptic device on SOFA's liver2.obj (1170 vertices) (issue 22): the two-rate scheme of
 * fiberfluid.h, "Haptics". A simulated device thread ticks at 1 kHz: each tick hands the probe's
 * pose (a sphere of radius 0.15, a tenth of the liver's size) to fbf_haptic_force and reads the
 * force back; the probe presses down on the top of the liver by 0.1 over the first second,
 * slides 0.3 sideways over the next 1.5 s and lifts off in the last half. The frame thread (this
 * one) calls fbf_haptic_sync at 60 Hz: a step of the body to the device's last pose and the next
 * contact model.
 * Usage: haptic [output folder, default out] [mesh, default ../shared/meshes/liver2.obj].
 * Prints the tick time's median, 99th percentile and largest, the sync's median, and the
 * tick's force against the full step's at the same poses (each sync is a full fbf_body_step at
 * the pose the device gave last; the tick at that pose ran on the model before it); writes
 * haptic_force.svg (the force on the probe over time, ticks and steps) and haptic.svg (the
 * liver at rest and under the probe at the deepest point of the slide). */
#define _POSIX_C_SOURCE 200809L
#include "example_def.h"
#include <fiberfluid.h>

#include "svg.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define RADIUS 0.15
#define DEPTH 0.1
#define SLIDE 0.3
enum { RATE = 1000, TICKS = 3 * RATE, FRAME_HZ = 60, MAX_FRAMES = 4 * FRAME_HZ };

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void sleep_until(double t)
{
    struct timespec ts;
    ts.tv_sec = (time_t)t;
    ts.tv_nsec = (long)((t - (double)ts.tv_sec) * 1e9);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) != 0) {}
}

static int compare(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* What the device thread records, tick by tick. */
typedef struct device {
    fbf_haptic *h;
    double top[3];              /* the probe's centre touching the top vertex */
    double pose[TICKS][3];      /* the probe's centre at each tick */
    double force[TICKS][3];     /* the force on it */
    double own[TICKS][3];       /* the model's own force (less the blend of a handover) */
    double seconds[TICKS];      /* fbf_haptic_force's wall clock */
    int ticks;                  /* done so far */
    int failed;
    int done;                   /* set (atomically) when the last tick is done */
} device;

/* The probe's centre at time t: down by DEPTH over 1 s, along x by SLIDE over 1.5 s, up. */
static void path(const device *d, double t, double p[3])
{
    const double down = t < 1.0 ? t : t < 2.5 ? 1.0 : fmax(0.0, 1.0 - (t - 2.5) / 0.5);
    const double along = t < 1.0 ? 0.0 : t < 2.5 ? (t - 1.0) / 1.5 : 1.0;
    p[0] = d->top[0] + SLIDE * along;
    p[1] = d->top[1] - DEPTH * down;
    p[2] = d->top[2];
}

static void *device_thread(void *arg)
{
    device *d = arg;
    const double start = now();
    fbf_haptic_info info;
    int i, k;
    for (i = 0; i < TICKS; i++) {
        double t0;
        sleep_until(start + (double)i / RATE);
        path(d, (double)i / RATE, d->pose[i]);
        t0 = now();
        if (fbf_haptic_force(d->h, d->pose[i], NULL, d->force[i], NULL) != FBF_OK) d->failed++;
        d->seconds[i] = now() - t0;
        fbf_haptic_get_info(d->h, &info);
        for (k = 0; k < 3; k++) d->own[i][k] = d->force[i][k] - info.correction[k];
        d->ticks = i + 1;
    }
    __atomic_store_n(&d->done, 1, __ATOMIC_RELEASE);
    return NULL;
}

/* The frames' records: the pose each sync stepped to and the full step's force there. */
typedef struct frames {
    double pose[MAX_FRAMES][3], force[MAX_FRAMES][3], time[MAX_FRAMES], seconds[MAX_FRAMES];
    int count;
    double *shape, shape_pose[3]; /* the positions at the end of the slide, and the probe's */
    double *settled;              /* the positions under gravity before the probe pushed */
    int shape_taken;
} frames;

static int fail(const char *what, fbf_status st, const char *detail)
{
    fprintf(stderr, "%s: %s (%s)\n", what, fbf_status_string(st), detail ? detail : "");
    return 1;
}

/* The liver on its lowest 5 % (y is up in SOFA's files) under gravity, settled. */
static fbf_status make_body(const fbf_mesh *m, fbf_body **out, char *error, size_t size)
{
    fbf_body_def def = example_def(m, 30.0, 3.0, 1.0);
    const double gravity[3] = {0.0, -10.0, 0.0};
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    fbf_status st;
    int i;
    def.cull_concave = 1;
    for (i = 0; i < m->vertex_count; i++)
        lo = fmin(lo, m->positions[3 * i + 1]), hi = fmax(hi, m->positions[3 * i + 1]);
    if ((st = fbf_body_create_ex(&def, out, error, size)) != FBF_OK) return st;
    for (i = 0; i < m->vertex_count; i++)
        if (m->positions[3 * i + 1] <= lo + 0.05 * (hi - lo)) fbf_body_fix(*out, i, FBF_AXIS_ALL);
    fbf_body_set_acceleration(*out, gravity);
    return fbf_body_step(*out, 4);
}

/* The probe touching the highest vertex of the settled liver from above. */
static fbf_status add_probe(fbf_body *b, int n, double top[3], int *id)
{
    double *x = malloc(3 * sizeof *x * (size_t)n);
    fbf_tool_def td = fbf_default_tool_def();
    int i, best = 0;
    if (!x || fbf_body_get_positions(b, x) != FBF_OK) return free(x), FBF_E_NOMEM;
    for (i = 1; i < n; i++)
        if (x[3 * i + 1] > x[3 * best + 1]) best = i;
    top[0] = x[3 * best], top[1] = x[3 * best + 1] + RADIUS, top[2] = x[3 * best + 2];
    free(x);
    td.shape = FBF_TOOL_SPHERE;
    td.radius = RADIUS;
    memcpy(td.position, top, sizeof td.position);
    return fbf_body_add_tool(b, &td, id);
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* The frame loop at FRAME_HZ until the device is done. */
static int run_frames(fbf_body *b, int id, device *d, frames *f)
{
    const double start = now();
    while (!__atomic_load_n(&d->done, __ATOMIC_ACQUIRE)) {
        double t0 = now();
        fbf_status st = fbf_haptic_sync(d->h);
        if (st != FBF_OK) return fail("sync", st, fbf_body_get_last_error(b));
        if (f->count < MAX_FRAMES) {
            f->seconds[f->count] = now() - t0;
            f->time[f->count] = t0 - start;
            fbf_body_get_tool_pose(b, id, f->pose[f->count], NULL);
            fbf_body_get_tool_force(b, id, f->force[f->count], NULL);
            if (!f->shape_taken && f->time[f->count] >= 2.45 && f->shape) {
                fbf_body_get_positions(b, f->shape);
                memcpy(f->shape_pose, f->pose[f->count], sizeof f->shape_pose);
                f->shape_taken = 1;
            }
            f->count++;
        }
        sleep_until(start + (double)(f->count) / FRAME_HZ);
    }
    return 0;
}

/* The tick's model at each frame's pose against the full step there: the median and largest
 * |F_tick - F_step| / |F_step| over the frames where the probe pushes, and the largest over
 * the peak |F_step|. */
static void compare_with_steps(const device *d, const frames *f, double *median, double *worst,
                               double *of_peak, int *count)
{
    double diff[MAX_FRAMES], peak = 0.0;
    int k, i, n = 0;
    *of_peak = 0.0;
    for (k = 0; k < f->count; k++) peak = fmax(peak, norm3(f->force[k]));
    for (k = 0; k < f->count; k++) {
        const double *F = f->force[k];
        if (norm3(F) <= 1e-9) continue;
        for (i = d->ticks - 1; i >= 0; i--)
            if (!memcmp(d->pose[i], f->pose[k], sizeof d->pose[i])) break;
        if (i < 0) continue;
        {
            const double e[3] = {d->own[i][0] - F[0], d->own[i][1] - F[1], d->own[i][2] - F[2]};
            diff[n++] = norm3(e) / norm3(F);
            *of_peak = fmax(*of_peak, norm3(e) / peak);
        }
    }
    *count = n;
    *median = *worst = 0.0;
    if (!n) return;
    qsort(diff, (size_t)n, sizeof *diff, compare);
    *median = diff[n / 2];
    *worst = diff[n - 1];
}

static double fpeak_force(const frames *f)
{
    double peak = 0.0;
    int k;
    for (k = 0; k < f->count; k++) peak = fmax(peak, norm3(f->force[k]));
    return peak > 0.0 ? peak : 1.0;
}

/* The largest |F_i - F_i-1| over the ticks (own: of the models' own forces), over peak. */
static double largest_change(const device *d, int own, double peak)
{
    double worst = 0.0;
    int i, k;
    for (i = 1; i < d->ticks; i++) {
        double e[3];
        for (k = 0; k < 3; k++)
            e[k] = own ? d->own[i][k] - d->own[i - 1][k] : d->force[i][k] - d->force[i - 1][k];
        worst = fmax(worst, norm3(e));
    }
    return worst / peak;
}

static int write_plot(const char *dir, const device *d, const frames *f)
{
    static double tt[TICKS], ft[TICKS], ts[MAX_FRAMES], fs[MAX_FRAMES];
    char path[512];
    svg_plot p;
    int i;
    for (i = 0; i < d->ticks; i++) tt[i] = (double)i / RATE, ft[i] = norm3(d->force[i]);
    for (i = 0; i < f->count; i++) ts[i] = f->time[i], fs[i] = norm3(f->force[i]);
    svg_plot_init(&p);
    p.title = "haptic probe on liver2: the force at 1 kHz ticks and at 60 Hz steps";
    p.xlabel = "time (s)";
    p.ylabel = "|force on the probe| (model units)";
    p.series_count = 2;
    p.series[0].n = d->ticks, p.series[0].x = tt, p.series[0].y = ft;
    p.series[0].label = "fbf_haptic_force (device thread, 1 kHz)";
    p.series[1].n = f->count, p.series[1].x = ts, p.series[1].y = fs;
    p.series[1].label = "fbf_body_step in fbf_haptic_sync (60 Hz)";
    snprintf(path, sizeof path, "%s/haptic_force.svg", dir);
    return svg_write_plot(path, &p);
}

static int write_scene(const char *dir, const fbf_mesh *m, const frames *f, const double top[3],
                       double volume_ratio)
{
    svg_scene s;
    svg_tool probe;
    char path[512];
    if (!f->shape_taken) return -1;
    memset(&probe, 0, sizeof probe);
    probe.shape = SVG_TOOL_SPHERE;
    probe.radius = RADIUS;
    memcpy(probe.rest_center, top, sizeof probe.rest_center);
    memcpy(probe.center, f->shape_pose, sizeof probe.center);
    svg_scene_init(&s);
    s.title = "liver2 under the haptic probe at the end of the slide";
    s.rest_label = "settled under gravity, the probe touching";
    s.deformed_label = "pressed by 0.1 and slid by 0.3 (|u| from settled)";
    s.vertex_count = m->vertex_count, s.rest = f->settled, s.deformed = f->shape;
    s.triangle_count = m->triangle_count, s.triangles = m->triangles;
    s.view[0] = 0.0, s.view[1] = -0.2, s.view[2] = -1.0; /* from the front, a little above */
    s.up[0] = 0.0, s.up[1] = 1.0, s.up[2] = 0.0;
    s.tool_count = 1, s.tools = &probe;
    s.volume_ratio = volume_ratio;
    snprintf(path, sizeof path, "%s/haptic.svg", dir);
    return svg_write_scene(path, &s);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "out";
    const char *mesh = argc > 2 ? argv[2] : "../shared/meshes/liver2.obj";
    static device d;
    static frames f;
    fbf_mesh m;
    fbf_body *b = NULL;
    pthread_t thread;
    char err[256] = "";
    double sorted[TICKS], fmedian, fworst, fpeak;
    int id = -1, n, rc = 0;
    fbf_status st = fbf_mesh_load_obj(mesh, NULL, &m, err, sizeof err);
    if (st != FBF_OK) return fail(mesh, st, err);
    if ((st = make_body(&m, &b, err, sizeof err)) != FBF_OK) return fail("body", st, err);
    if ((st = add_probe(b, m.vertex_count, d.top, &id)) != FBF_OK ||
        (st = fbf_body_haptic_begin(b, id, &d.h)) != FBF_OK)
        return fail("probe", st, fbf_body_get_last_error(b));
    f.shape = malloc(3 * sizeof *f.shape * (size_t)m.vertex_count);
    f.settled = malloc(3 * sizeof *f.settled * (size_t)m.vertex_count);
    if (!f.shape || !f.settled || fbf_body_get_positions(b, f.settled) != FBF_OK)
        return fail("memory", FBF_E_NOMEM, NULL);
    if (pthread_create(&thread, NULL, device_thread, &d) != 0) return fail("thread", 0, NULL);
    rc = run_frames(b, id, &d, &f);
    pthread_join(thread, NULL);
    if (rc || d.failed) return rc ? rc : fail("ticks", FBF_E_INVALID_ARGUMENT, "a tick failed");
    memcpy(sorted, d.seconds, sizeof sorted);
    qsort(sorted, TICKS, sizeof *sorted, compare);
    compare_with_steps(&d, &f, &fmedian, &fworst, &fpeak, &n);
    printf("liver2 (%d vertices), a sphere probe of radius %g pressed %g and slid %g\n",
           m.vertex_count, RADIUS, DEPTH, SLIDE);
    printf("device thread: %d ticks at %d Hz; tick median %.1f us, p99 %.1f us, max %.1f us\n",
           TICKS, RATE, 1e6 * sorted[TICKS / 2], 1e6 * sorted[(TICKS * 99) / 100],
           1e6 * sorted[TICKS - 1]);
    memcpy(sorted, f.seconds, (size_t)f.count * sizeof *sorted);
    qsort(sorted, (size_t)f.count, sizeof *sorted, compare);
    printf("frame thread: %d syncs at %d Hz; sync median %.2f ms, max %.2f ms\n", f.count,
           FRAME_HZ, 1e3 * sorted[f.count / 2], 1e3 * sorted[f.count - 1]);
    printf("the tick's model (of the frame before) vs the full step at the same pose, %d "
           "frames in contact: median %.2e, max %.2e of |F| there; max %.2e of the peak |F|\n",
           n, fmedian, fworst, fpeak);
    printf("largest change of the force from one tick to the next: %.2e of the peak |F| (%.2e "
           "without the handover's blend)\n", largest_change(&d, 0, fpeak_force(&f)),
           largest_change(&d, 1, fpeak_force(&f)));
    if (write_plot(dir, &d, &f) != 0 ||
        write_scene(dir, &m, &f, d.top, fbf_body_get_volume(b) / fbf_body_get_rest_volume(b)) != 0)
        rc = fail("svg", FBF_E_IO, dir);
    free(f.shape);
    free(f.settled);
    fbf_haptic_end(d.h);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return rc;
}
