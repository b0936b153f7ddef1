/* A drag at interactive rates (issue 13): SOFA's liver2.obj (1170 vertices) resting on its
 * lowest vertices, one vertex on top pulled sideways frame by frame, as a haptic device or a
 * trainer's mouse would. Each frame is fbf_body_set_force + fbf_body_step(body, 1) +
 * fbf_body_get_positions_f. Three bodies:
 *   linear      the rest shape's factor; a frame is a combination of cached response columns;
 *               half-way through the drag a second vertex is grabbed (a new fix: a constraint
 *               on the factor, no factorization);
 *   nonlinear   each frame's current-shape system by CG on the factor in hand;
 *   refactor    nonlinear, refactoring every increment (refactor_iterations = 0, 0.3.0's way).
 * Then four copies of the linear body (fbf_body_clone) share its factor, and a fourth body is
 * dragged by a patch instead of a point (fbf_body_grab: the top's vertices within two mean
 * edge lengths, moved sideways to 9 % of the height; linear mode, rows on the factor).
 * Usage: drag [output folder, default out] [mesh, default ../shared/meshes/liver2.obj].
 * Prints the median frame time of each body and the gap between the nonlinear two; writes
 * drag.svg (rest and dragged, nonlinear) and drag_frames.svg (the frame times). */
#define _POSIX_C_SOURCE 200809L
#include "example_def.h"
#include <fiberfluid.h>

#include "svg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { FRAMES = 60 };

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int fail(const char *what, fbf_status st, const char *detail)
{
    fprintf(stderr, "%s: %s (%s)\n", what, fbf_status_string(st), detail ? detail : "");
    return 1;
}

static int compare(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(const double *t, int n)
{
    double s[FRAMES];
    memcpy(s, t, (size_t)n * sizeof *s);
    qsort(s, (size_t)n, sizeof *s, compare);
    return s[n / 2];
}

/* The mesh's vertical range (y is up in SOFA's files), its lowest 5 % fixed by the caller. */
typedef struct scene {
    const fbf_mesh *m;
    double lo, hi, edge; /* the vertical range, the mean edge length */
    int top, grab; /* the dragged vertex (highest) and the one grabbed half-way */
} scene;

static scene make_scene(const fbf_mesh *m)
{
    scene s = {m, m->positions[1], m->positions[1], 0.0, 0, 0};
    int i, c, k;
    for (i = 0; i < m->vertex_count; i++) {
        const double y = m->positions[3 * i + 1];
        if (y < s.lo) s.lo = y;
        if (y > s.hi) s.hi = y, s.top = i;
    }
    for (i = 0; i < m->triangle_count; i++) /* each edge twice */
        for (c = 0; c < 3; c++) {
            const int a = m->triangles[3 * i + c], b = m->triangles[3 * i + (c + 1) % 3];
            double e2 = 0.0;
            for (k = 0; k < 3; k++)
                e2 += pow(m->positions[3 * a + k] - m->positions[3 * b + k], 2);
            s.edge += sqrt(e2) / (3.0 * m->triangle_count);
        }
    s.grab = (s.top + m->vertex_count / 2) % m->vertex_count;
    return s;
}

static fbf_status make_body(const scene *s, fbf_mode mode, int refactor_iterations,
                            fbf_body **out, char *error, size_t size)
{
    fbf_body_def def = example_def(s->m, 30.0, 3.0, 1.0);
    const double gravity[3] = {0.0, -10.0, 0.0};
    fbf_status st;
    int i;
    def.cull_concave = 1;
    def.solver = FBF_SOLVER_BLOCK; /* CG preconditions with the dense factor (README) */
    def.mode = mode;
    def.refactor_iterations = refactor_iterations;
    if ((st = fbf_body_create_ex(&def, out, error, size)) != FBF_OK) return st;
    for (i = 0; i < s->m->vertex_count; i++)
        if (s->m->positions[3 * i + 1] <= s->lo + 0.05 * (s->hi - s->lo))
            fbf_body_fix(*out, i, FBF_AXIS_ALL);
    fbf_body_set_acceleration(*out, gravity);
    return fbf_body_step(*out, 4); /* settled under gravity (and factored) before the drag */
}

/* Frame k of the drag: the top vertex pulled sideways, a little more each frame. */
static fbf_status frame(fbf_body *b, const scene *s, int k, float *xyz, double *seconds)
{
    const double f[3] = {0.004 * (k + 1), 0.0, 0.0};
    double t0 = now();
    fbf_status st = fbf_body_set_force(b, s->top, f);
    if (st == FBF_OK) st = fbf_body_step(b, 1);
    if (st == FBF_OK) st = fbf_body_get_positions_f(b, xyz);
    *seconds = now() - t0;
    return st;
}

static int drag(fbf_body *b, const scene *s, int grab, float *xyz, double *t, const char *name)
{
    int k;
    for (k = 0; k < FRAMES; k++) {
        fbf_status st;
        if (grab && k == FRAMES / 2) fbf_body_fix(b, s->grab, FBF_AXIS_ALL);
        if ((st = frame(b, s, k, xyz, &t[k])) != FBF_OK)
            return fail(name, st, fbf_body_last_error(b));
    }
    return 0;
}

/* The top's patch (two mean edge lengths) grabbed where the settled body has it and dragged
 * sideways to 9 % of the height over FRAMES frames; t[k] the frame times. */
static int grab_drag(fbf_body *b, const scene *s, float *xyz, double *t)
{
    double *x = malloc(3 * sizeof *x * (size_t)s->m->vertex_count), d[3] = {0.0, 0.0, 0.0}, f[3];
    int id = -1, k, count = 0, refactored = 0;
    fbf_step_stats stats;
    fbf_status st = x ? fbf_body_get_positions(b, x) : FBF_E_NOMEM;
    if (st == FBF_OK) st = fbf_body_grab(b, x + 3 * s->top, 2.0 * s->edge, &id);
    free(x);
    if (st != FBF_OK ||
        (st = fbf_body_get_grab_vertices(b, id, 0, NULL, NULL, &count)) != FBF_OK)
        return fail("grab", st, fbf_body_get_last_error(b));
    for (k = 0; k < FRAMES; k++) {
        const double t0 = now();
        d[0] = 0.09 * (s->hi - s->lo) * (k + 1) / FRAMES;
        if ((st = fbf_body_move_grab(b, id, d)) != FBF_OK ||
            (st = fbf_body_step(b, 1)) != FBF_OK ||
            (st = fbf_body_get_grab_force(b, id, f)) != FBF_OK ||
            (st = fbf_body_get_positions_f(b, xyz)) != FBF_OK)
            return fail("grab", st, fbf_body_get_last_error(b));
        t[k] = now() - t0;
        fbf_body_get_stats(b, &stats);
        refactored += stats.refactorizations;
    }
    printf("a patch of %d vertices dragged to %.3g (9 %% of the height): median frame %.3f ms "
           "(the first, its columns, %.3f ms), %d factorizations, its force (%.4g, %.3g, %.3g)\n",
           count, d[0], 1e3 * median(t, FRAMES), 1e3 * t[0], refactored, f[0], f[1], f[2]);
    return 0;
}

static double largest_gap(const fbf_body *a, const fbf_body *b, int n, double *u_max)
{
    double *xa = malloc(6 * sizeof *xa * (size_t)n), *xb = xa + 3 * n, *rest, gap = 0.0;
    int k;
    *u_max = 0.0;
    if (!xa || !(rest = malloc(3 * sizeof *rest * (size_t)n))) return free(xa), -1.0;
    fbf_body_get_positions(a, xa);
    fbf_body_get_positions(b, xb);
    fbf_body_get_rest_positions(a, rest);
    for (k = 0; k < 3 * n; k++) {
        gap = fmax(gap, fabs(xa[k] - xb[k]));
        *u_max = fmax(*u_max, fabs(xa[k] - rest[k]));
    }
    free(xa);
    free(rest);
    return gap;
}

static int pictures(const char *dir, const scene *s, fbf_body *b, const double *t)
{
    const int n = s->m->vertex_count;
    const double view[3] = {0.0, 0.0, -1.0}, up[3] = {0.0, 1.0, 0.0};
    double *rest = malloc(6 * sizeof *rest * (size_t)n), *now_xyz = rest + 3 * n, x[FRAMES],
           ms[FRAMES];
    char path[1024];
    int k, rc;
    if (!rest) return 1;
    fbf_body_get_rest_positions(b, rest);
    fbf_body_get_positions(b, now_xyz);
    snprintf(path, sizeof path, "%s/drag.svg", dir);
    rc = svg_write_pair(path, "liver2 dragged sideways by its top vertex (nonlinear, CG)", n,
                        rest, now_xyz, s->m->triangle_count, s->m->triangles, view, up);
    for (k = 0; k < FRAMES; k++) x[k] = k, ms[k] = 1e3 * t[k];
    snprintf(path, sizeof path, "%s/drag_frames.svg", dir);
    rc |= svg_write_curve(path, "nonlinear drag frames by CG on the factor in hand", "frame",
                          "milliseconds", FRAMES, x, ms);
    free(rest);
    return rc;
}

static int run(const char *dir, const fbf_mesh *m)
{
    const scene s = make_scene(m);
    fbf_body *body[3] = {NULL, NULL, NULL}, *copy[4] = {NULL}, *grabbed = NULL;
    double t[3][FRAMES], gap, u_max;
    float *xyz = malloc(3 * sizeof *xyz * (size_t)m->vertex_count);
    const char *names[3] = {"linear", "nonlinear", "refactor"};
    char error[256];
    fbf_status st;
    int k, rc = xyz ? 0 : 1;
    for (k = 0; k < 3 && rc == 0; k++) {
        st = make_body(&s, k ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR, k == 2 ? 0 : 30, &body[k],
                       error, sizeof error);
        if (st != FBF_OK) rc = fail(names[k], st, body[k] ? fbf_body_last_error(body[k]) : error);
        if (rc == 0) rc = drag(body[k], &s, k == 0, xyz, t[k], names[k]);
    }
    if (rc == 0) {
        printf("%d vertices; median frame: linear %.3f ms (a new fix at frame %d: %.3f ms), "
               "nonlinear by CG %.2f ms, nonlinear refactoring %.2f ms\n", m->vertex_count,
               1e3 * median(t[0], FRAMES), FRAMES / 2, 1e3 * t[0][FRAMES / 2],
               1e3 * median(t[1], FRAMES), 1e3 * median(t[2], FRAMES));
        gap = largest_gap(body[1], body[2], m->vertex_count, &u_max);
        printf("CG and refactoring after %d frames: %.2g apart, |u| up to %.3g (%.2g of it)\n",
               FRAMES, gap, u_max, gap / u_max);
        for (k = 0; k < 4 && rc == 0; k++)
            if ((st = fbf_body_clone(body[0], &copy[k])) != FBF_OK)
                rc = fail("clone", st, fbf_body_last_error(body[0]));
        for (k = 0; k < 4 && rc == 0; k++)
            if ((st = frame(copy[k], &s, FRAMES + k, xyz, &gap)) != FBF_OK)
                rc = fail("copy", st, fbf_body_last_error(copy[k]));
        if (rc == 0) printf("4 copies of the linear body share its factor and step on\n");
    }
    if (rc == 0 && (st = make_body(&s, FBF_MODE_LINEAR, 30, &grabbed, error, sizeof error)) !=
                       FBF_OK)
        rc = fail("grab", st, grabbed ? fbf_body_get_last_error(grabbed) : error);
    if (rc == 0) rc = grab_drag(grabbed, &s, xyz, t[0]);
    if (rc == 0 && pictures(dir, &s, body[1], t[1]) != 0) rc = fail("svg", FBF_E_IO, dir);
    for (k = 0; k < 4; k++) fbf_body_destroy(copy[k]);
    for (k = 0; k < 3; k++) fbf_body_destroy(body[k]);
    fbf_body_destroy(grabbed);
    free(xyz);
    return rc;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "out";
    const char *path = argc > 2 ? argv[2] : "../shared/meshes/liver2.obj";
    fbf_mesh m;
    char error[256];
    fbf_status st = fbf_mesh_load_obj(path, NULL, &m, error, sizeof error);
    int rc;
    if (st != FBF_OK) return fail(path, st, error);
    rc = run(dir, &m);
    fbf_mesh_free(&m);
    return rc;
}
