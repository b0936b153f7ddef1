/* Issue 20, the mesh corpus: the shared closed meshes and segmentation-style meshes made by
 * tests/corpus.c, each hung by its top, squeezed between two plates and dragged by a patch.
 *
 * Every body is the table's: Y = gamma = 3, rho = 1, linear mode, the concave culling
 * (cull_concave = 1), the defaults otherwise (exact volume, midpoint steps, eliminated fixes).
 * One body per mesh is made (the culling is most of the cost) and each scenario steps a clone.
 *   hung:     the top 10 % of the z range fixed, gravity -z scaled so that the largest
 *             displacement of one increment is 1 % and then 3 % of the bounding-box diagonal
 *             (the table of issue 20; a unit run measures the scale), from rest each time;
 *   squeezed: no gravity, the vertex nearest the box's centre held in x and y, the body between
 *             a plate under it and one over it that is lowered by 2.5 % and then 5 % of the
 *             height, one increment each;
 *   dragged:  no gravity, the bottom 10 % fixed, the patch within two edge lengths (their mean
 *             at the vertex) of the topmost vertex moved along +x by a quarter and then a half
 *             of that radius, weighted smoothly from its centre to its rim (drag_to, which
 *             stands for the grab API). The weight's steepest slope is 1.54 / radius: a drag
 *             of 0.65 radius would turn the patch's own triangles over.
 * A test per mesh runs the three and reports every check that fails, scenario by scenario.
 * Under AddressSanitizer the largest meshes are left out and reported as skipped (see
 * SANITIZER_MAX_VERTICES); fandisk.obj (6475 vertices: culling it takes 10 s) runs only with
 * FBF_LONG_TESTS=1, and is not squeezed: held by the plates alone, its first increment takes
 * over 10 minutes (its flat top puts 1785 vertices within 5 % of the upper plate; along y it
 * takes 16 s). */
#include "corpus.h"
#include "helpers.h"
#include "suites.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Under the sanitizers (3 to 5 times slower) the meshes above this many vertices are skipped:
 * liver-smooth, spot, malleus, cow and the 2000-vertex blob take 18 s of the 24 s of the plain
 * run here; under ASan and UBSan the suite then takes 13 s (37 s with those up to 2500). */
#define SANITIZER_MAX_VERTICES 1500

static const double identity_rot[4] = {0.0, 0.0, 0.0, 1.0};
static const double flip_x_rot[4] = {1.0, 0.0, 0.0, 0.0}; /* 180 degrees about x */

/* ---------------------------------------------------------------------------------------------
 * The corpus.
 */
typedef struct shared_mesh {
    const char *file;
    int repair;    /* fbf_mesh_repair first (the body refuses the file as it is) */
    int long_test; /* only with FBF_LONG_TESTS=1 (else recorded as skipped) */
    int no_squeeze; /* not squeezed (recorded as skipped): too slow */
} shared_mesh;

/* The closed meshes of ../shared/meshes (stanford-bunny is open). liver.obj's 42 unused
 * vertices make the body refuse it; repaired, it is accepted. cow.obj's non-manifold vertex
 * (two fans, every edge of two triangles) is accepted. */
static const shared_mesh SHARED[] = {
    {"ball.obj", 0, 0, 0},         {"liver.obj", 1, 0, 0},  {"liver2.obj", 0, 0, 0},
    {"liver-smooth.obj", 0, 1, 0}, {"spot.obj", 0, 1, 0},   {"malleus.obj", 0, 0, 0},
    {"cow.obj", 0, 1, 0},          {"fandisk.obj", 0, 1, 1},
};
#define SHARED_COUNT ((int)(sizeof SHARED / sizeof SHARED[0]))

/* Generated meshes: grid, slice thickness and size of CT and MR segmentations, decimated to a
 * few hundred to 2000 vertices. */
static const corpus_blob_def GENERATED[] = {
    {1, 32, 1.0, 1.0, 800},  /* isotropic voxels */
    {2, 40, 2.5, 0.8, 400},  /* thick slices, coarse: the stairs of the slices stay */
    {3, 24, 1.0, 1.5, 300},  /* a small grid */
    {4, 40, 1.0, 1.0, 2000}, /* fine */
    {5, 36, 1.5, 1.0, 1200},
};
#define GENERATED_COUNT ((int)(sizeof GENERATED / sizeof GENERATED[0]))

static void generate(const corpus_blob_def *def, fbf_mesh *m, char *name, size_t size)
{
    corpus_blob_info info;
    const fbf_status st = corpus_blob(def, m, &info);
    snprintf(name, size, "blob seed %llu grid %d slice %g -> %d vertices", def->seed, def->grid,
             def->slice, def->target_vertices);
    ck_assert_msg(st == FBF_OK, "%s: %s", name, fbf_status_string(st));
}

static void load_shared(const shared_mesh *s, fbf_mesh *m)
{
    char path[1024], err[256] = "";
    fbf_mesh raw;
    fbf_mesh_report after;
    fbf_status st = fbf_mesh_load_obj(test_mesh_path(s->file, path, sizeof path), NULL, &raw,
                                      err, sizeof err);
    ck_assert_msg(st == FBF_OK, "%s: %s (%s)", path, fbf_status_string(st), err);
    if (!s->repair) {
        *m = raw;
        return;
    }
    st = fbf_mesh_repair(&raw, 0.0, NULL, m, &after);
    ck_assert_msg(st == FBF_OK, "%s repaired: %s", s->file, after.message);
    fbf_mesh_free(&raw);
}

/* ---------------------------------------------------------------------------------------------
 * What a scenario found: every failed check of a mesh, one after the other.
 */
typedef struct findings {
    char text[4096];
    int count;
} findings;

static int expect(findings *f, int ok, const char *format, ...)
{
    size_t len = strlen(f->text);
    va_list ap;
    if (ok) return 1;
    f->count++;
    if (len + 4 < sizeof f->text) {
        snprintf(f->text + len, sizeof f->text - len, "\n  ");
        len = strlen(f->text);
        va_start(ap, format);
        vsnprintf(f->text + len, sizeof f->text - len, format, ap);
        va_end(ap);
    }
    return 0;
}

/* A step of one increment; a failure is a finding, with the library's message. */
static int step_ok(findings *f, fbf_body *b, const char *what)
{
    const fbf_status st = fbf_body_step(b, 1);
    return expect(f, st == FBF_OK, "%s: %s: %s", what, fbf_status_string(st),
                  fbf_body_get_last_error(b));
}

static int volume_kept(findings *f, const fbf_body *b, const char *what)
{
    const double e = fbf_body_get_volume(b) / fbf_body_get_rest_volume(b) - 1.0;
    return expect(f, fabs(e) <= 1e-9, "%s: V/V0 - 1 = %.3g", what, e);
}

/* The deformed surface is still a mesh a body accepts (closed, nothing degenerate). */
static int still_a_body(findings *f, const fbf_body *b, const char *what)
{
    fbf_mesh now;
    fbf_mesh_report r;
    fbf_status st;
    ck_assert_int_eq(fbf_body_to_mesh(b, NULL, &now), FBF_OK);
    st = fbf_mesh_check(&now, 0.0, &r);
    fbf_mesh_free(&now);
    return expect(f, st == FBF_OK, "%s: the deformed mesh: %s", what, r.message);
}

/* ---------------------------------------------------------------------------------------------
 * The meshes' measures.
 */
typedef struct shape {
    const fbf_mesh *m;
    double lo[3], hi[3], diag;
} shape;

static shape measure(const fbf_mesh *m)
{
    shape s;
    int i, d;
    s.m = m;
    for (d = 0; d < 3; d++) s.lo[d] = s.hi[d] = m->positions[d];
    for (i = 1; i < m->vertex_count; i++)
        for (d = 0; d < 3; d++) {
            s.lo[d] = fmin(s.lo[d], m->positions[3 * i + d]);
            s.hi[d] = fmax(s.hi[d], m->positions[3 * i + d]);
        }
    s.diag = 0.0;
    for (d = 0; d < 3; d++) s.diag += (s.hi[d] - s.lo[d]) * (s.hi[d] - s.lo[d]);
    s.diag = sqrt(s.diag);
    return s;
}

static double max_norm(const double *u, int n)
{
    double worst = 0.0;
    int i;
    for (i = 0; i < n; i++)
        worst = fmax(worst, sqrt(u[3 * i] * u[3 * i] + u[3 * i + 1] * u[3 * i + 1] +
                                 u[3 * i + 2] * u[3 * i + 2]));
    return worst;
}

static double *displacements(const fbf_body *b)
{
    const int n = fbf_body_get_vertex_count(b);
    double *u = malloc(3 * (size_t)n * sizeof *u);
    ck_assert_ptr_nonnull(u);
    ck_assert_int_eq(fbf_body_get_displacements(b, u), FBF_OK);
    return u;
}

static fbf_body *clone_of(fbf_body *base)
{
    fbf_body *b = NULL;
    ck_assert_int_eq(fbf_body_clone(base, &b), FBF_OK);
    return b;
}

/* Fixes (axes) every vertex whose z is within `band` of the top (top != 0) or the bottom. */
static int fix_band(fbf_body *b, const shape *s, int top, double band, unsigned axes)
{
    int i, count = 0;
    for (i = 0; i < s->m->vertex_count; i++) {
        const double z = s->m->positions[3 * i + 2];
        if (top ? z >= s->hi[2] - band : z <= s->lo[2] + band) {
            ck_assert_int_eq(fbf_body_fix(b, i, axes), FBF_OK);
            count++;
        }
    }
    return count;
}

/* ---------------------------------------------------------------------------------------------
 * (a) Hung: the table of issue 20 at 1 % and 3 %.
 */
static void hung(fbf_body *base, const shape *s, const char *name, findings *f)
{
    static const double fractions[2] = {0.01, 0.03};
    const int n = s->m->vertex_count;
    fbf_body *b = clone_of(base);
    double g[3] = {0.0, 0.0, -1e-4}, unit, *u;
    int k, i;
    (void)fix_band(b, s, 1, 0.1 * (s->hi[2] - s->lo[2]), FBF_AXIS_ALL);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    if (!step_ok(f, b, "hung, the unit run")) {
        fbf_body_destroy(b);
        return;
    }
    u = displacements(b);
    unit = max_norm(u, n);
    free(u);
    ck_assert_msg(unit > 0.0, "%s: the unit run did not move", name);
    for (k = 0; k < 2; k++) {
        char what[64];
        double worst, sag = 0.0, held = 0.0;
        int free_count = 0;
        snprintf(what, sizeof what, "hung at %g %%", 100 * fractions[k]);
        ck_assert_int_eq(fbf_body_reset(b), FBF_OK);
        g[2] = -1e-4 * fractions[k] * s->diag / unit;
        ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
        if (!step_ok(f, b, what)) continue;
        u = displacements(b);
        worst = max_norm(u, n) / s->diag;
        (void)expect(f, worst >= 0.9 * fractions[k] && worst <= 1.1 * fractions[k],
                     "%s: the largest displacement is %.3g of the diagonal", what, worst);
        for (i = 0; i < n; i++) {
            if (fbf_body_get_fixed_axes(b, i)) {
                held = fmax(held, max_norm(u + 3 * i, 1));
                continue;
            }
            sag += u[3 * i + 2];
            free_count++;
        }
        (void)expect(f, held == 0.0, "%s: a fixed vertex moved by %g", what, held);
        (void)expect(f, sag < 0.0, "%s: the free vertices went up on the whole (%g)", what,
                     sag / free_count);
        (void)volume_kept(f, b, what);
        (void)still_a_body(f, b, what);
        free(u);
    }
    fbf_body_destroy(b);
}

/* ---------------------------------------------------------------------------------------------
 * (b) Squeezed between two plates.
 */
static int add_plate(fbf_body *b, double z, const double rot[4])
{
    fbf_tool_def td = fbf_default_tool_def();
    int id = -1;
    td.shape = FBF_TOOL_PLANE;
    td.position[2] = z;
    memcpy(td.rotation, rot, sizeof td.rotation);
    ck_assert_int_eq(fbf_body_add_tool(b, &td, &id), FBF_OK);
    return id;
}

static fbf_tool_contact contact_of(const fbf_body *b, int id)
{
    fbf_tool_contact c;
    ck_assert_int_eq(fbf_body_get_tool_contact(b, id, &c), FBF_OK);
    return c;
}

static int nearest_vertex(const fbf_mesh *m, const double p[3])
{
    double best = HUGE_VAL;
    int i, at = 0;
    for (i = 0; i < m->vertex_count; i++) {
        const double *x = m->positions + 3 * i;
        const double d2 = (x[0] - p[0]) * (x[0] - p[0]) + (x[1] - p[1]) * (x[1] - p[1]) +
                          (x[2] - p[2]) * (x[2] - p[2]);
        if (d2 < best) best = d2, at = i;
    }
    return at;
}

/* The sum of the 3N vector v over the vertices. */
static void sum_over_vertices(const double *v, int n, double out[3])
{
    int i, d;
    out[0] = out[1] = out[2] = 0.0;
    for (i = 0; i < n; i++)
        for (d = 0; d < 3; d++) out[d] += v[3 * i + d];
}

static void squeezed(fbf_body *base, const shape *s, findings *f)
{
    static const double fractions[2] = {0.025, 0.05};
    const int n = s->m->vertex_count;
    const double height = s->hi[2] - s->lo[2];
    const double centre[3] = {0.5 * (s->lo[0] + s->hi[0]), 0.5 * (s->lo[1] + s->hi[1]),
                              0.5 * (s->lo[2] + s->hi[2])};
    fbf_body *b = clone_of(base);
    double *x = malloc(3 * (size_t)n * sizeof *x), *r = malloc(3 * (size_t)n * sizeof *r);
    double last = 0.0;
    int lower, upper, k, i;
    ck_assert_ptr_nonnull(x);
    ck_assert_ptr_nonnull(r);
    /* the plates alone hold the body in z (a pin in z too would carry what the upper plate
     * pushes, a point load that turns the triangles around it over) */
    ck_assert_int_eq(fbf_body_fix(b, nearest_vertex(s->m, centre), FBF_AXIS_X | FBF_AXIS_Y),
                     FBF_OK);
    lower = add_plate(b, s->lo[2], identity_rot); /* solid below the body */
    upper = add_plate(b, s->hi[2], flip_x_rot);   /* solid above it */
    for (k = 0; k < 2; k++) {
        const double top = s->hi[2] - fractions[k] * height, at[3] = {0.0, 0.0, top};
        fbf_tool_contact cl, cu;
        double deepest = 0.0, held[3], pushed[3], sum[3];
        char what[64];
        int d;
        snprintf(what, sizeof what, "squeezed by %g %%", 100 * fractions[k]);
        ck_assert_int_eq(fbf_body_set_tool_pose(b, upper, at, flip_x_rot), FBF_OK);
        if (!step_ok(f, b, what)) break;
        ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
        for (i = 0; i < n; i++)
            deepest = fmax(deepest, fmax(x[3 * i + 2] - top, s->lo[2] - x[3 * i + 2]));
        cl = contact_of(b, lower);
        cu = contact_of(b, upper);
        (void)expect(f, deepest <= 1e-9 * height, "%s: a vertex %.3g inside a plate", what,
                     deepest);
        (void)expect(f, cl.active_vertices > 0 && cu.active_vertices > 0,
                     "%s: %d and %d vertices on the plates", what, cl.active_vertices,
                     cu.active_vertices);
        (void)expect(f, cu.force[2] > last, "%s: the upper plate's force %.6g (the last %.6g)",
                     what, cu.force[2], last);
        last = cu.force[2];
        /* no gravity, frictionless plates: the plates balance each other, what they push is
         * the contact forces (the tools' forces are the body's on them, the contact forces
         * theirs on the body), and the pin carries nothing */
        ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
        sum_over_vertices(r, n, held);
        ck_assert_int_eq(fbf_body_get_contact_forces(b, x), FBF_OK);
        sum_over_vertices(x, n, pushed);
        for (d = 0; d < 3; d++) sum[d] = cl.force[d] + cu.force[d];
        (void)expect(f, max_norm(sum, 1) <= 1e-9 * cu.force[2] &&
                            max_norm(pushed, 1) <= 1e-9 * cu.force[2] &&
                            max_norm(held, 1) <= 1e-9 * cu.force[2],
                     "%s: plates (%.6g %.6g %.6g) and (%.6g %.6g %.6g), contact forces (%.3g %.3g "
                     "%.3g), reactions (%.3g %.3g %.3g)", what, cl.force[0], cl.force[1],
                     cl.force[2], cu.force[0], cu.force[1], cu.force[2], pushed[0], pushed[1],
                     pushed[2], held[0], held[1], held[2]);
        (void)volume_kept(f, b, what);
        (void)still_a_body(f, b, what);
    }
    free(x);
    free(r);
    fbf_body_destroy(b);
}

/* The drag: a grab (fbf_body_grab, the smooth falloff) of the patch within radius of vertex
 * centre, moved by fbf_body_move_grab. */
enum { MAX_PATCH = 256 };

typedef struct patch {
    int id, count;            /* count 0 until the first drag_to */
    int vertex[MAX_PATCH];    /* the grab's vertices and weights (fbf_body_get_grab_vertices) */
    double weight[MAX_PATCH];
} patch;

/* Moves the patch within radius of vertex centre to d, each vertex by its weight times d, from
 * the next step on; the first call grabs it, and checks the weights against (1 - (r/R)^2)^2 of
 * the rest distances. */
static void drag_to(fbf_body *b, const fbf_mesh *m, int centre, double radius, const double d[3],
                    patch *p)
{
    int k;
    if (p->count == 0) {
        const double *c = m->positions + 3 * centre;
        ck_assert_int_eq(fbf_body_grab(b, c, radius, &p->id), FBF_OK);
        ck_assert_int_eq(fbf_body_get_grab_vertices(b, p->id, MAX_PATCH, p->vertex, p->weight,
                                                    &p->count), FBF_OK);
        ck_assert_int_le(p->count, MAX_PATCH);
        for (k = 0; k < p->count; k++) {
            const double *x = m->positions + 3 * p->vertex[k];
            const double r2 = ((x[0] - c[0]) * (x[0] - c[0]) + (x[1] - c[1]) * (x[1] - c[1]) +
                               (x[2] - c[2]) * (x[2] - c[2])) / (radius * radius);
            ck_assert_double_lt(r2, 1.0);
            ck_assert_double_le(fabs(p->weight[k] - (1.0 - r2) * (1.0 - r2)), 1e-14);
        }
    }
    ck_assert_int_eq(fbf_body_move_grab(b, p->id, d), FBF_OK);
}

/* The force the body exerts on the patch (on the grabber): minus the grab's force on the body
 * (fbf_body_get_grab_force), which must be the sum of the patch's reactions. */
static void drag_force(const fbf_body *b, const patch *p, double force[3])
{
    double *r = malloc(3 * (size_t)fbf_body_get_vertex_count(b) * sizeof *r), grab[3];
    int k, d;
    ck_assert_ptr_nonnull(r);
    ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
    ck_assert_int_eq(fbf_body_get_grab_force(b, p->id, grab), FBF_OK);
    force[0] = force[1] = force[2] = 0.0;
    for (k = 0; k < p->count; k++)
        for (d = 0; d < 3; d++) force[d] += r[3 * p->vertex[k] + d];
    for (d = 0; d < 3; d++)
        ck_assert_msg(fabs(force[d] + grab[d]) <= 1e-9 * (fabs(grab[0]) + fabs(grab[1]) +
                                                          fabs(grab[2])),
                      "the grab's force %.17g, the patch's reactions %.17g (axis %d)", grab[d],
                      force[d], d);
    free(r);
}

/* The mean length of the edges at vertex v. */
static double edge_at(const fbf_mesh *m, int v)
{
    double sum = 0.0;
    int t, c, count = 0;
    for (t = 0; t < m->triangle_count; t++)
        for (c = 0; c < 3; c++) {
            const double *a = m->positions + 3 * m->triangles[3 * t + c];
            const double *b = m->positions + 3 * m->triangles[3 * t + (c + 1) % 3];
            if (m->triangles[3 * t + c] != v && m->triangles[3 * t + (c + 1) % 3] != v) continue;
            sum += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                        (a[2] - b[2]) * (a[2] - b[2]));
            count++;
        }
    ck_assert_int_gt(count, 0);
    return sum / count;
}

static void dragged(fbf_body *base, const shape *s, findings *f)
{
    static const double fractions[2] = {0.05, 0.1};
    const int n = s->m->vertex_count;
    fbf_body *b = clone_of(base);
    patch p;
    double last = 0.0, radius, *r = malloc(3 * (size_t)n * sizeof *r);
    int k, i, d, top = 0;
    ck_assert_ptr_nonnull(r);
    for (i = 1; i < n; i++)
        if (s->m->positions[3 * i + 2] > s->m->positions[3 * top + 2]) top = i;
    radius = 2.0 * edge_at(s->m, top);
    p.count = 0;
    (void)fix_band(b, s, 0, 0.1 * (s->hi[2] - s->lo[2]), FBF_AXIS_ALL);
    for (k = 0; k < 2; k++) {
        const double D[3] = {fractions[k] * radius, 0.0, 0.0};
        double *u, pull[3], total[3], off = 0.0;
        char what[64];
        snprintf(what, sizeof what, "dragged by %g of the patch's radius", fractions[k]);
        drag_to(b, s->m, top, radius, D, &p);
        if (k == 0) {
            ck_assert_int_ge(p.count, 3);
            for (i = 0; i < p.count; i++) /* the patch is clear of the base */
                ck_assert_double_gt(s->m->positions[3 * p.vertex[i] + 2],
                                    s->lo[2] + 0.1 * (s->hi[2] - s->lo[2]));
        }
        if (!step_ok(f, b, what)) break;
        u = displacements(b);
        for (i = 0; i < p.count; i++)
            for (d = 0; d < 3; d++)
                off = fmax(off, fabs(u[3 * p.vertex[i] + d] - p.weight[i] * D[d]));
        (void)expect(f, off <= 1e-9 * D[0], "%s: the patch is %.3g off its target", what, off);
        (void)expect(f, max_norm(u, n) <= D[0] * (1.0 + 1e-9),
                     "%s: a vertex moved by %.3g, more than the patch (%.3g)", what,
                     max_norm(u, n), D[0]);
        drag_force(b, &p, pull);
        ck_assert_int_eq(fbf_body_get_reactions(b, r), FBF_OK);
        sum_over_vertices(r, n, total);
        /* the body holds the patch back, more the further it goes, and no load is applied: the
         * patch's and the base's reactions balance */
        (void)expect(f, pull[0] < last, "%s: the patch's force along x %.6g (the last %.6g)",
                     what, pull[0], last);
        (void)expect(f, max_norm(total, 1) <= 1e-8 * max_norm(pull, 1),
                     "%s: the reactions sum to (%.3g %.3g %.3g), the patch's (%.3g %.3g %.3g)",
                     what, total[0], total[1], total[2], pull[0], pull[1], pull[2]);
        last = pull[0];
        (void)volume_kept(f, b, what);
        (void)still_a_body(f, b, what);
        free(u);
    }
    free(r);
    fbf_body_destroy(b);
}

/* ---------------------------------------------------------------------------------------------
 * One mesh through the three scenarios.
 */
static void run_corpus_mesh(const fbf_mesh *m, const char *name, int squeeze)
{
    fbf_body_def def = test_sphere_def(m, FBF_MODE_LINEAR);
    const shape s = measure(m);
    findings f;
    fbf_body *base = NULL;
    char err[256] = "";
    fbf_status st;
    def.cull_concave = 1;
    st = fbf_body_create_ex(&def, &base, err, sizeof err);
    ck_assert_msg(st == FBF_OK, "%s: create: %s (%s)", name, fbf_status_string(st), err);
    memset(&f, 0, sizeof f);
    hung(base, &s, name, &f);
    if (squeeze) squeezed(base, &s, &f);
    dragged(base, &s, &f);
    fbf_body_destroy(base);
    ck_assert_msg(f.count == 0, "%s (%d vertices): %d check(s) failed:%s", name, m->vertex_count,
                  f.count, f.text);
}

/* Whether the mesh is left out of this run (recorded as a skip): a long test without
 * FBF_LONG_TESTS=1, a large mesh under the sanitizers. */
static int skipped_here(const fbf_mesh *m, const char *name, int long_test)
{
    const char *env = getenv("FBF_LONG_TESTS");
    char what[160];
    if (long_test && !(env && strcmp(env, "1") == 0)) {
        snprintf(what, sizeof what, "%s (%d vertices) without FBF_LONG_TESTS=1", name,
                 m->vertex_count);
    } else if (TEST_UNDER_ASAN && m->vertex_count > SANITIZER_MAX_VERTICES) {
        snprintf(what, sizeof what, "%s (%d vertices) under the sanitizers", name,
                 m->vertex_count);
    } else {
        return 0;
    }
    test_skip(what);
    return 1;
}

START_TEST(shared_mesh_hung_squeezed_dragged)
{
    fbf_mesh m;
    load_shared(&SHARED[_i], &m);
    if (!skipped_here(&m, SHARED[_i].file, SHARED[_i].long_test)) {
        if (SHARED[_i].no_squeeze) {
            char what[160];
            snprintf(what, sizeof what, "%s (%d vertices) squeezed", SHARED[_i].file,
                     m.vertex_count);
            test_skip(what);
        }
        run_corpus_mesh(&m, SHARED[_i].file, !SHARED[_i].no_squeeze);
    }
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(generated_mesh_hung_squeezed_dragged)
{
    fbf_mesh m;
    char name[96];
    generate(&GENERATED[_i], &m, name, sizeof name);
    if (!skipped_here(&m, name, 0)) run_corpus_mesh(&m, name, 1);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * The meshes themselves.
 */

/* Pins which shared meshes a body accepts as they are: all the closed ones but liver.obj, whose
 * unused vertices fbf_mesh_repair drops (fbf_mesh_check is OK exactly when fbf_body_create
 * accepts). */
START_TEST(shared_meshes_accepted)
{
    int k;
    for (k = 0; k < SHARED_COUNT; k++) {
        char path[1024];
        fbf_mesh raw, fixed;
        fbf_mesh_report r;
        fbf_status st;
        ck_assert_int_eq(fbf_mesh_load_obj(test_mesh_path(SHARED[k].file, path, sizeof path), NULL,
                                           &raw, NULL, 0), FBF_OK);
        st = fbf_mesh_check(&raw, 0.0, &r);
        if (SHARED[k].repair) {
            ck_assert_msg(st == FBF_E_BAD_MESH && r.unused_vertices == 42, "%s: %s, %d unused",
                          SHARED[k].file, fbf_status_string(st), r.unused_vertices);
            ck_assert_int_eq(fbf_mesh_repair(&raw, 0.0, NULL, &fixed, &r), FBF_OK);
            ck_assert_int_eq(fixed.vertex_count, raw.vertex_count - 42);
            fbf_mesh_free(&fixed);
        } else {
            ck_assert_msg(st == FBF_OK, "%s: %s", SHARED[k].file, r.message);
        }
        fbf_mesh_free(&raw);
    }
}
END_TEST

/* Every generated mesh of the corpus, and of 24 more seeds on the corpus's grids, is a mesh the
 * body accepts (fbf_mesh_check OK: closed, manifold, consistently oriented outward, nothing
 * degenerate), of one piece and genus 0, decimated to its target, and keeps the segmentation's
 * stairs (creases) and slivers. */
START_TEST(generated_meshes_closed_genus_0)
{
    int k;
    for (k = 0; k < GENERATED_COUNT + 24; k++) {
        corpus_blob_def def = GENERATED[k % GENERATED_COUNT];
        fbf_mesh m;
        fbf_mesh_report r;
        corpus_stats st;
        char name[96];
        fbf_status check;
        if (k >= GENERATED_COUNT) def.seed = 100 + (unsigned long long)k;
        generate(&def, &m, name, sizeof name);
        check = fbf_mesh_check(&m, 0.0, &r);
        ck_assert_msg(check == FBF_OK, "%s: %s", name, r.message);
        ck_assert_msg(r.components == 1 && r.volume > 0.0, "%s: %d components, volume %g", name,
                      r.components, r.volume);
        ck_assert_int_eq(corpus_measure(&m, &st), FBF_OK);
        ck_assert_msg(st.euler == 2, "%s: Euler characteristic %d (genus %d)", name, st.euler,
                      (2 - st.euler) / 2);
        ck_assert_msg(m.vertex_count == def.target_vertices, "%s: %d vertices", name,
                      m.vertex_count);
        ck_assert_msg(st.creases >= m.triangle_count / 20 && st.slivers >= m.triangle_count / 50,
                      "%s: %d creases, %d slivers of %d triangles", name, st.creases, st.slivers,
                      m.triangle_count);
        fbf_mesh_free(&m);
    }
}
END_TEST

static int same_mesh(const fbf_mesh *a, const fbf_mesh *b)
{
    return a->vertex_count == b->vertex_count && a->triangle_count == b->triangle_count &&
           memcmp(a->positions, b->positions, 3 * (size_t)a->vertex_count * sizeof(double)) == 0 &&
           memcmp(a->triangles, b->triangles, 3 * (size_t)a->triangle_count * sizeof(int)) == 0;
}

/* The same def gives the same mesh bit for bit; another seed another mesh. Without decimation
 * the surface is the marching tetrahedra's: closed, genus 0, and its volume is the voxels'
 * to within the half voxel layer the midpoints cut off or add. */
START_TEST(generator_deterministic)
{
    corpus_blob_def def = GENERATED[0];
    corpus_blob_info info;
    fbf_mesh a, b, c;
    fbf_mesh_report r;
    corpus_stats st;
    char name[96];
    double voxels;
    generate(&def, &a, name, sizeof name);
    generate(&def, &b, name, sizeof name);
    ck_assert(same_mesh(&a, &b));
    def.seed++;
    generate(&def, &c, name, sizeof name);
    ck_assert(!same_mesh(&a, &c));
    fbf_mesh_free(&a);
    fbf_mesh_free(&b);
    fbf_mesh_free(&c);
    def.target_vertices = 0;
    ck_assert_int_eq(corpus_blob(&def, &a, &info), FBF_OK);
    ck_assert_int_eq(a.vertex_count, info.extracted_vertices);
    ck_assert_int_eq(fbf_mesh_check(&a, 0.0, &r), FBF_OK);
    ck_assert_int_eq(corpus_measure(&a, &st), FBF_OK);
    ck_assert_int_eq(st.euler, 2);
    voxels = info.voxels * def.spacing * def.spacing * def.spacing * def.slice;
    ck_assert_msg(fabs(r.volume / voxels - 1.0) < 0.05, "volume %g, voxels %g", r.volume, voxels);
    fbf_mesh_free(&a);
    def.grid = 4;
    ck_assert_int_eq(corpus_blob(&def, &a, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(a.vertex_count, 0);
}
END_TEST

Suite *corpus_suite(void)
{
    Suite *s = suite_create("corpus");
    TCase *meshes = tcase_create("meshes");
    TCase *shared = tcase_create("shared");
    TCase *generated = tcase_create("generated");
    tcase_add_test(meshes, shared_meshes_accepted);
    tcase_add_test(meshes, generated_meshes_closed_genus_0);
    tcase_add_test(meshes, generator_deterministic);
    tcase_set_timeout(meshes, 120);
    tcase_add_loop_test(shared, shared_mesh_hung_squeezed_dragged, 0, SHARED_COUNT);
    tcase_set_timeout(shared, 600);
    tcase_add_loop_test(generated, generated_mesh_hung_squeezed_dragged, 0, GENERATED_COUNT);
    tcase_set_timeout(generated, 600);
    suite_add_tcase(s, meshes);
    suite_add_tcase(s, shared);
    suite_add_tcase(s, generated);
    return s;
}
