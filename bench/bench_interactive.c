/*
 * Section "interactive" (issue 13): what a simulator's frame costs on the paths of 0.4.0, each
 * against the path it replaces, measured in the same run on bodies that take the same frames.
 *
 * The bodies are those of tests/test_interactive.c: Y = 3, gamma = 1, the def's defaults
 * otherwise (rho = 1, exact volume, midpoint stepping, the default solver, refactor_iterations
 * and column_cache_bytes), the vertices in the top 10 % of the rest shape's z range fixed. A
 * frame is what a host does per displayed frame of a drag: fbf_body_set_force on one vertex
 * (frame k: k DRAG_X (hi - lo) along x and k DRAG_Z (hi - lo) along z, hi - lo the rest z
 * range), fbf_body_step(b, 1) and fbf_body_get_positions_f; its wall clock is timed. Every body
 * first takes WARM_FRAMES untimed frames (the first also sets gravity GRAVITY -z and factors,
 * the second caches the dragged vertex's columns in linear mode), then the timed frames, the
 * bodies of a case in turn per frame (a busy moment of the machine falls on all alike); the
 * figures are medians over the timed frames. diff: max |x - x_ref| / max |x_ref - rest| over the
 * timed frames, x_ref the positions of the path replaced after the same frames.
 *
 *   drag frame  liver2, its lowest vertex dragged: nonlinear mode with CG on the factor in hand
 *               (the default) against refactoring every increment (refactor_iterations = 0), and
 *               against the linear frame (target h1: <= 3x);
 *   increment   the icosphere of 2562 vertices (--quick: 642), midpoint and Euler stepping: one
 *               nonlinear CG increment (a frame of its lowest vertex's drag) against refactoring
 *               (refactor_iterations = 0) and against one factorization (the refactoring body's
 *               fbf_timings.factor per factorization; targets h2, h3: <= 1/10); the note gives
 *               fbf_body_refactor's wall clock on the CG body after its frames;
 *   new fix     liver2 (--quick: the 642 sphere), linear mode: in round r the r-th lowest vertex
 *               is fixed (all axes) just before a drag frame of the lowest vertex never fixed,
 *               held as constraints on the factor (the default), against a plain frame of the
 *               solve path (column_cache_bytes = 0, a third body: the plain step was a
 *               solve; target h4: <= 2x), against a plain drag frame of the same body the frame
 *               before (by columns) and against the refactor path (fbf_body_refactor right
 *               after the fix, on a second body taking the same frames); after each round fbf_body_refactor absorbs the fix and an untimed frame
 *               caches the dragged vertex's columns again;
 *   columns     linear drag frames from cached columns against the solve path
 *               (column_cache_bytes = 0): liver-smooth (--quick: liver2; target h5: <= 0.1 ms;
 *               its gravity and forces times LIVER_SMOOTH_LOAD, bench.h) and the 10242 sphere
 *               (not in --quick; target h6: <= 0.3 ms); one factorization per body, two bodies per
 *               mesh.
 * The targets count the answers as target a does: CG equal to refactoring to CG_SAME of |u|, the
 * new fix to the refactor path and the columns to the solve path to EXACT_SAME. Like the other
 * sections' targets a FAIL does not fail the run; a step that fails does (a mesh that does not
 * load leaves its rows "not run", as the solvers' skipped cases).
 */
#include "bench.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define YOUNG 3.0
#define GAMMA 1.0
#define GRAVITY 0.5
#define TOP 0.1           /* the fixed share of the z range */
#define DRAG_X 0.002      /* force per frame, times the z range */
#define DRAG_Z (-0.001)
#define CG_SAME 1e-8      /* CG vs refactoring (issue 13) */
#define EXACT_SAME 1e-10  /* columns vs solving, constraints vs refactoring */
#define FRAME_LIMIT 3.0   /* h1: nonlinear / linear frame */
#define FACTOR_LIMIT 0.1  /* h2, h3: CG increment / one factorization */
#define FIX_LIMIT 2.0     /* h4: frame with a new fix / plain frame */
#define LIVER_LIMIT 1e-4  /* h5: seconds */
#define SPHERE_LIMIT 3e-4 /* h6: seconds */

enum { WARM_FRAMES = 2, MAX_FRAMES = 64, REFACTOR_RUNS = 3 };

static const char *const CASE_NAMES[IA_CASES] = {
    "nonlinear_vs_refactor", "nonlinear_vs_linear", "midpoint_vs_refactor", "midpoint_vs_factor",
    "euler_vs_refactor",     "euler_vs_factor",     "fix_vs_drag",          "fix_vs_refactor",
    "fix_vs_solve",          "columns_liver",       "columns_sphere"};

/* Timed frames of cheap cases (liver2, liver-smooth) and of costly ones (N = 2562, 10242, a
 * factorization per round). */
static int cheap_runs(const bench_options *o)
{
    const int n = o->quick ? o->repeats : 3 * o->repeats;
    return n < MAX_FRAMES ? n : MAX_FRAMES;
}

static int costly_runs(const bench_options *o)
{
    const int n = o->quick && o->repeats > 3 ? 3 : o->repeats;
    return n < MAX_FRAMES - 2 ? n : MAX_FRAMES - 2;
}

/* ---------------------------------------------------------------------------------------------
 * A mesh and what the frames need of it.
 */
typedef struct rig {
    fbf_mesh m;
    char name[24];
    double lo, hi; /* rest z range */
    double load;   /* gravity and drag forces times this (1 but on liver-smooth) */
    int *order;    /* vertices by rest z, lowest first (ties by index) */
    float *xyz;    /* the host's copy of the positions */
    double *x, *x_ref;
} rig;

typedef struct z_of {
    double z;
    int v;
} z_of;

static int by_z(const void *a, const void *b)
{
    const z_of *p = a, *q = b;
    return p->z < q->z ? -1 : p->z > q->z ? 1 : (p->v > q->v) - (p->v < q->v);
}

/* subdivisions > 0: that icosphere; else the file of the mesh folder. Nonzero on failure (note). */
static int rig_load(rig *r, const char *file, int subdivisions, const bench_options *o,
                    char *note, size_t size)
{
    const size_t n3 = 3 * sizeof(double);
    char path[1024], err[160] = "";
    z_of *z;
    fbf_status st;
    int i, N;
    memset(r, 0, sizeof *r);
    if (subdivisions > 0) {
        st = fbf_mesh_icosphere(subdivisions, 1.0, NULL, &r->m);
    } else {
        snprintf(path, sizeof path, "%s/%s", o->meshes, file);
        st = fbf_mesh_load_obj(path, NULL, &r->m, err, sizeof err);
    }
    if (st != FBF_OK) {
        snprintf(note, size, "cannot load %s: %s %.100s", subdivisions > 0 ? "icosphere" : file,
                 fbf_status_string(st), err);
        return -1;
    }
    N = r->m.vertex_count;
    if (subdivisions > 0) snprintf(r->name, sizeof r->name, "icosphere-%d", N);
    else snprintf(r->name, sizeof r->name, "%s", file);
    z = malloc((size_t)N * sizeof *z);
    r->order = malloc((size_t)N * sizeof *r->order);
    r->xyz = malloc((size_t)N * 3 * sizeof *r->xyz);
    r->x = malloc((size_t)N * n3);
    r->x_ref = malloc((size_t)N * n3);
    if (!z || !r->order || !r->xyz || !r->x || !r->x_ref) {
        free(z);
        snprintf(note, size, "out of memory");
        return -1;
    }
    for (i = 0; i < N; i++) z[i].z = r->m.positions[3 * i + 2], z[i].v = i;
    qsort(z, (size_t)N, sizeof *z, by_z);
    for (i = 0; i < N; i++) r->order[i] = z[i].v;
    r->lo = z[0].z;
    r->hi = z[N - 1].z;
    r->load = 1.0;
    free(z);
    return 0;
}

static void rig_free(rig *r)
{
    free(r->order), free(r->xyz), free(r->x), free(r->x_ref);
    fbf_mesh_free(&r->m);
}

/* ---------------------------------------------------------------------------------------------
 * Bodies and their frames.
 */
typedef struct record { /* timed frames of one path */
    double t[MAX_FRAMES];
    double factor[MAX_FRAMES]; /* fbf_timings.factor per factorization, frames that factored */
    int runs, factored;
    long factorizations, iterations, column_solves;
    double assembly, factor_s, solve; /* fbf_timings summed over the frames */
} record;

typedef struct path {
    fbf_body *b;
    record rec;
    char note[160];
} path;

static int path_failed(path *p, const char *what, fbf_status st)
{
    snprintf(p->note, sizeof p->note, "%s: %s: %.120s", what, fbf_status_string(st),
             fbf_body_last_error(p->b));
    return -1;
}

/* A body of the test material on r's mesh, its top TOP of z fixed. */
static int body_new(const rig *r, fbf_mode mode, fbf_stepping stepping, int refactor_iterations,
                    size_t cap, path *p)
{
    fbf_body_def def = fbf_default_body_def();
    char err[160] = "";
    fbf_status st;
    int i;
    memset(p, 0, sizeof *p);
    def.vertex_count = r->m.vertex_count;
    def.positions = r->m.positions;
    def.triangle_count = r->m.triangle_count;
    def.triangles = r->m.triangles;
    def.young[0] = def.young[1] = def.young[2] = YOUNG;
    def.surface_tension = GAMMA;
    def.mode = mode;
    def.stepping = stepping;
    def.refactor_iterations = refactor_iterations;
    def.column_cache_bytes = cap;
    if ((st = fbf_body_create_ex(&def, &p->b, err, sizeof err)) != FBF_OK) {
        snprintf(p->note, sizeof p->note, "create: %s: %.120s", fbf_status_string(st), err);
        return -1;
    }
    for (i = 0; st == FBF_OK && i < r->m.vertex_count; i++)
        if (r->m.positions[3 * i + 2] >= r->hi - TOP * (r->hi - r->lo))
            st = fbf_body_fix(p->b, i, FBF_AXIS_ALL);
    return st == FBF_OK ? 0 : path_failed(p, "fix", st);
}

/* Frame k of the drag of `vertex` on p's body: first the fix of `fix` (>= 0) and then, when
 * `refactor`, fbf_body_refactor; the force, one increment, the positions as floats. Timed into
 * rec when it is not NULL. Nonzero on failure (p->note says why). */
static int frame(rig *r, path *p, record *rec, int vertex, int k, int fix, int refactor)
{
    const double size = r->load * (r->hi - r->lo);
    const double f[3] = {DRAG_X * k * size, 0.0, DRAG_Z * k * size};
    fbf_step_stats stats;
    fbf_timings tm;
    fbf_status st = FBF_OK;
    double t0 = now();
    if (fix >= 0 && (st = fbf_body_fix(p->b, fix, FBF_AXIS_ALL)) != FBF_OK)
        return path_failed(p, "fix", st);
    if (refactor && (st = fbf_body_refactor(p->b)) != FBF_OK)
        return path_failed(p, "refactor", st);
    if ((st = fbf_body_set_force(p->b, vertex, f)) == FBF_OK &&
        (st = fbf_body_step(p->b, 1)) == FBF_OK)
        st = fbf_body_get_positions_f(p->b, r->xyz);
    t0 = now() - t0;
    if (st != FBF_OK) return path_failed(p, "frame", st);
    if (!rec || rec->runs >= MAX_FRAMES) return 0;
    if ((st = fbf_body_get_stats(p->b, &stats)) != FBF_OK ||
        (st = fbf_body_get_timings(p->b, &tm)) != FBF_OK)
        return path_failed(p, "stats", st);
    rec->t[rec->runs++] = t0;
    rec->factorizations += stats.refactorizations;
    rec->iterations += stats.krylov_iterations;
    rec->column_solves += stats.column_solves;
    rec->assembly += tm.assembly;
    rec->factor_s += tm.factor;
    rec->solve += tm.solve;
    if (stats.refactorizations > 0)
        rec->factor[rec->factored++] = tm.factor / stats.refactorizations;
    return 0;
}

/* Gravity and the WARM_FRAMES untimed frames of `vertex`'s drag. */
static int warm(rig *r, path *p, int vertex)
{
    const double g[3] = {0.0, 0.0, -GRAVITY * r->load};
    fbf_status st = fbf_body_set_acceleration(p->b, g);
    int k;
    if (st != FBF_OK) return path_failed(p, "gravity", st);
    for (k = 1; k <= WARM_FRAMES; k++)
        if (frame(r, p, NULL, vertex, k, -1, 0) != 0) return -1;
    return 0;
}

/* *diff = max(*diff, max |x_a - x_ref| / max |x_ref - rest|). */
static int compare(rig *r, path *a, path *ref, double *diff)
{
    const int n = 3 * r->m.vertex_count;
    double d = 0.0, u = 0.0;
    fbf_status st;
    int k;
    if ((st = fbf_body_get_positions(a->b, r->x)) != FBF_OK) return path_failed(a, "positions", st);
    if ((st = fbf_body_get_positions(ref->b, r->x_ref)) != FBF_OK)
        return path_failed(ref, "positions", st);
    for (k = 0; k < n; k++) {
        d = fmax(d, fabs(r->x[k] - r->x_ref[k]));
        u = fmax(u, fabs(r->x_ref[k] - r->m.positions[k]));
    }
    if (u > 0.0) *diff = fmax(*diff, d / u);
    return 0;
}

static double median_of(const double *t, int count)
{
    double c[MAX_FRAMES];
    if (count <= 0) return -1.0;
    memcpy(c, t, (size_t)count * sizeof *c);
    return median(c, count);
}

/* Every path's warm-up, then `runs` timed frames of each in turn on the lowest vertex; *diff of
 * a against ref after each (when a is given). Nonzero when a path failed (its note says why). */
static int run_frames(rig *r, path *const *p, int count, int runs, path *a, path *ref,
                      double *diff)
{
    const int v = r->order[0];
    int i, k;
    *diff = 0.0;
    for (i = 0; i < count; i++)
        if (warm(r, p[i], v) != 0) return -1;
    for (k = WARM_FRAMES + 1; k <= WARM_FRAMES + runs; k++) {
        for (i = 0; i < count; i++)
            if (frame(r, p[i], &p[i]->rec, v, k, -1, 0) != 0) return -1;
        if (a && compare(r, a, ref, diff) != 0) return -1;
    }
    return 0;
}

/* The first note of a failed path, or "". */
static const char *failure(path *const *p, int count)
{
    int i;
    for (i = 0; i < count; i++)
        if (p[i]->note[0]) return p[i]->note;
    return "";
}

/* What a case's rows say when they were not measured: the mesh that did not load (a skip, not a
 * failure of the run), or the path that failed. */
static void case_why(char *why, size_t size, const char *load, int rc, path *const *p, int count)
{
    if (load[0]) snprintf(why, size, "not run: %.150s", load);
    else if (rc) snprintf(why, size, "failed: %.150s", failure(p, count));
    else why[0] = '\0';
}

static void paths_destroy(path *const *p, int count)
{
    int i;
    for (i = 0; i < count; i++) fbf_body_destroy(p[i]->b), p[i]->b = NULL;
}

/* ---------------------------------------------------------------------------------------------
 * Rows.
 */
static interactive_row *row_new(interactive_table *t, interactive_case kind, const rig *r,
                                const char *path_name, const char *against)
{
    interactive_row *row;
    if (t->count >= MAX_INTERACTIVE_ROWS) return NULL;
    row = &t->rows[t->count++];
    memset(row, 0, sizeof *row);
    row->kind = kind;
    snprintf(row->mesh, sizeof row->mesh, "%s", r->name);
    row->N = r->m.vertex_count;
    snprintf(row->path, sizeof row->path, "%s", path_name);
    snprintf(row->against, sizeof row->against, "%s", against);
    row->seconds = row->reference = row->diff = -1.0;
    return row;
}

/* The row of rec against the reference seconds; why != "": not measured. */
static void row_add(interactive_table *t, interactive_case kind, const rig *r,
                    const char *path_name, const char *against, const record *rec,
                    double reference, double diff, const char *why)
{
    interactive_row *row = row_new(t, kind, r, path_name, against);
    if (!row) return;
    if (why[0] || !rec || rec->runs == 0) {
        snprintf(row->note, sizeof row->note, "%s", why[0] ? why : "not measured");
        return;
    }
    row->runs = rec->runs;
    row->seconds = median_of(rec->t, rec->runs);
    row->reference = reference;
    row->ratio = reference > 0.0 ? row->seconds / reference : 0.0;
    row->diff = diff;
    row->factorizations = (double)rec->factorizations / rec->runs;
    row->iterations = (double)rec->iterations / rec->runs;
    row->column_solves = (double)rec->column_solves / rec->runs;
    row->assembly = rec->assembly / rec->runs;
    row->factor = rec->factor_s / rec->runs;
    row->solve = rec->solve / rec->runs;
}

/* The first row of a case: its path's fbf_timings per frame ahead of the note. */
static void timings_note(interactive_row *row)
{
    char note[sizeof row->note];
    if (row->seconds < 0.0) return;
    snprintf(note, sizeof note, "of a frame: assembly %.3f, factor %.3f, solve %.3f ms%s%.100s",
             1e3 * row->assembly, 1e3 * row->factor, 1e3 * row->solve, row->note[0] ? "; " : "",
             row->note);
    memcpy(row->note, note, sizeof note);
}

/* ---------------------------------------------------------------------------------------------
 * The cases.
 */

/* Drag frames on liver2: linear, nonlinear refactoring, nonlinear CG. */
static int case_drag(interactive_table *t, const bench_options *o)
{
    static path lin, ref, cg;
    path *const p[3] = {&lin, &ref, &cg};
    const double t0 = now();
    char load[160] = "", why[200];
    double diff = -1.0;
    rig r;
    int rc = rig_load(&r, "liver2.obj", 0, o, load, sizeof load);
    memset(&lin, 0, sizeof lin), memset(&ref, 0, sizeof ref), memset(&cg, 0, sizeof cg);
    if (rc == 0)
        rc = body_new(&r, FBF_MODE_LINEAR, FBF_STEPPING_MIDPOINT,
                      FBF_DEFAULT_REFACTOR_ITERATIONS, FBF_DEFAULT_COLUMN_CACHE_BYTES, &lin) ||
             body_new(&r, FBF_MODE_NONLINEAR, FBF_STEPPING_MIDPOINT, 0,
                      FBF_DEFAULT_COLUMN_CACHE_BYTES, &ref) ||
             body_new(&r, FBF_MODE_NONLINEAR, FBF_STEPPING_MIDPOINT,
                      FBF_DEFAULT_REFACTOR_ITERATIONS, FBF_DEFAULT_COLUMN_CACHE_BYTES, &cg) ||
             run_frames(&r, p, 3, cheap_runs(o), &cg, &ref, &diff);
    case_why(why, sizeof why, load, rc, p, 3);
    if (!r.order) snprintf(r.name, sizeof r.name, "liver2.obj");
    row_add(t, IA_NONLINEAR_VS_REFACTOR, &r, "drag frame, nonlinear CG",
            "nonlinear, refactor every increment", &cg.rec,
            median_of(ref.rec.t, ref.rec.runs), diff, why);
    timings_note(&t->rows[t->count - 1]);
    row_add(t, IA_NONLINEAR_VS_LINEAR, &r, "drag frame, nonlinear CG", "linear frame (columns)",
            &cg.rec, median_of(lin.rec.t, lin.rec.runs), -1.0, why);
    fprintf(stderr, "  drag frames, %s: %d frames, %.1f s\n", r.name, cg.rec.runs, now() - t0);
    paths_destroy(p, 3);
    rig_free(&r);
    return rc && !load[0] ? -1 : 0;
}

/* Nonlinear increments at N = 2562 (--quick: 642): CG and refactoring, one stepping. */
static int case_increment(interactive_table *t, const bench_options *o, fbf_stepping stepping)
{
    static path ref, cg;
    path *const p[2] = {&ref, &cg};
    const int midpoint = stepping == FBF_STEPPING_MIDPOINT;
    const double t0 = now();
    double diff = -1.0, refactor[REFACTOR_RUNS];
    char load[160] = "", why[200], name[48];
    rig r;
    int k, rc = rig_load(&r, NULL, o->quick ? 3 : 4, o, load, sizeof load);
    memset(&ref, 0, sizeof ref), memset(&cg, 0, sizeof cg);
    if (rc == 0)
        rc = body_new(&r, FBF_MODE_NONLINEAR, stepping, 0, FBF_DEFAULT_COLUMN_CACHE_BYTES,
                      &ref) ||
             body_new(&r, FBF_MODE_NONLINEAR, stepping, FBF_DEFAULT_REFACTOR_ITERATIONS,
                      FBF_DEFAULT_COLUMN_CACHE_BYTES, &cg) ||
             run_frames(&r, p, 2, costly_runs(o), &cg, &ref, &diff);
    for (k = 0; rc == 0 && k < REFACTOR_RUNS; k++) { /* after the frames: it changes the factor */
        const double s = now();
        fbf_status st = fbf_body_refactor(cg.b);
        refactor[k] = now() - s;
        if (st != FBF_OK) rc = path_failed(&cg, "refactor", st);
    }
    case_why(why, sizeof why, load, rc, p, 2);
    if (!r.order) snprintf(r.name, sizeof r.name, "icosphere-%d", o->quick ? 642 : 2562);
    snprintf(name, sizeof name, "increment, %s, CG", midpoint ? "midpoint" : "Euler");
    row_add(t, midpoint ? IA_MIDPOINT_VS_REFACTOR : IA_EULER_VS_REFACTOR, &r, name,
            midpoint ? "increment, midpoint, refactoring" : "increment, Euler, refactoring",
            &cg.rec, median_of(ref.rec.t, ref.rec.runs), diff, why);
    timings_note(&t->rows[t->count - 1]);
    row_add(t, midpoint ? IA_MIDPOINT_VS_FACTOR : IA_EULER_VS_FACTOR, &r, name,
            "one factorization (refactoring's)", &cg.rec,
            median_of(ref.rec.factor, ref.rec.factored), -1.0, why);
    if (rc == 0) {
        interactive_row *row = &t->rows[t->count - 1];
        snprintf(row->note, sizeof row->note, "fbf_body_refactor on the CG body %.3e s (median "
                 "of %d); refactoring: %.2f factorizations per increment%s",
                 median_of(refactor, REFACTOR_RUNS), REFACTOR_RUNS,
                 (double)ref.rec.factorizations / ref.rec.runs,
                 o->quick ? "; --quick: icosphere-642, not 2562" : "");
    }
    fprintf(stderr, "  increments, %s, %s: %d frames, %.1f s\n", r.name,
            midpoint ? "midpoint" : "Euler", cg.rec.runs, now() - t0);
    paths_destroy(p, 2);
    rig_free(&r);
    return rc && !load[0] ? -1 : 0;
}

/* The rounds of the new-fix case (see the file's comment); nonzero on failure. */
static int fix_rounds(rig *r, path *a, path *b, path *c, record *plain, int runs, double *diff)
{
    const int w = r->order[runs]; /* dragged: below it only the vertices the rounds fix */
    path *const p[3] = {a, b, c};
    int i, round, k = WARM_FRAMES;
    fbf_status st;
    *diff = 0.0;
    for (i = 0; i < 3; i++)
        if (warm(r, p[i], w) != 0) return -1;
    for (round = 0; round < runs; round++) {
        const int v = r->order[round];
        k++; /* the plain drag frame */
        if (frame(r, a, plain, w, k, -1, 0) != 0 || frame(r, b, NULL, w, k, -1, 0) != 0 ||
            frame(r, c, &c->rec, w, k, -1, 0) != 0)
            return -1;
        k++; /* the frame with the new fix: constraints on a, refactoring on b */
        if (frame(r, a, &a->rec, w, k, v, 0) != 0 || frame(r, b, &b->rec, w, k, v, 1) != 0 ||
            compare(r, a, b, diff) != 0)
            return -1;
        if ((st = fbf_body_refactor(a->b)) != FBF_OK) return path_failed(a, "refactor", st);
        k++; /* untimed: the dragged vertex's columns on a's new factor */
        if (frame(r, a, NULL, w, k, -1, 0) != 0 || frame(r, b, NULL, w, k, -1, 0) != 0 ||
            frame(r, c, NULL, w, k, -1, 0) != 0)
            return -1;
    }
    return 0;
}

/* A drag frame with one new fix, linear mode, liver2 (--quick: the 642 sphere). */
static int case_fix(interactive_table *t, const bench_options *o)
{
    static path a, b, c;
    static record plain;
    path *const p[3] = {&a, &b, &c};
    const double t0 = now();
    const int runs = costly_runs(o);
    char load[160] = "", why[200];
    double diff = -1.0;
    rig r;
    int rc = rig_load(&r, "liver2.obj", o->quick ? 3 : 0, o, load, sizeof load);
    memset(&a, 0, sizeof a), memset(&b, 0, sizeof b), memset(&c, 0, sizeof c);
    memset(&plain, 0, sizeof plain);
    if (rc == 0)
        rc = body_new(&r, FBF_MODE_LINEAR, FBF_STEPPING_MIDPOINT,
                      FBF_DEFAULT_REFACTOR_ITERATIONS, FBF_DEFAULT_COLUMN_CACHE_BYTES, &a) ||
             body_new(&r, FBF_MODE_LINEAR, FBF_STEPPING_MIDPOINT,
                      FBF_DEFAULT_REFACTOR_ITERATIONS, FBF_DEFAULT_COLUMN_CACHE_BYTES, &b) ||
             body_new(&r, FBF_MODE_LINEAR, FBF_STEPPING_MIDPOINT,
                      FBF_DEFAULT_REFACTOR_ITERATIONS, 0, &c) ||
             fix_rounds(&r, &a, &b, &c, &plain, runs, &diff);
    case_why(why, sizeof why, load, rc, p, 3);
    if (!r.order) snprintf(r.name, sizeof r.name, o->quick ? "icosphere-642" : "liver2.obj");
    row_add(t, IA_FIX_VS_DRAG, &r, "frame + new fix (constraints)", "plain drag frame (columns)",
            &a.rec, median_of(plain.t, plain.runs), -1.0, why);
    row_add(t, IA_FIX_VS_REFACTOR, &r, "frame + new fix (constraints)",
            "fix + fbf_body_refactor + frame", &a.rec, median_of(b.rec.t, b.rec.runs), diff, why);
    row_add(t, IA_FIX_VS_SOLVE, &r, "frame + new fix (constraints)",
            "plain frame, solve path (cache 0)", &a.rec, median_of(c.rec.t, c.rec.runs), -1.0,
            why);
    if (rc == 0 && o->quick)
        snprintf(t->rows[t->count - 3].note, sizeof t->rows[0].note,
                 "--quick: icosphere-642, not liver2");
    timings_note(&t->rows[t->count - 3]);
    fprintf(stderr, "  new fixes, %s: %d rounds, %.1f s\n", r.name, a.rec.runs, now() - t0);
    paths_destroy(p, 3);
    rig_free(&r);
    return rc && !load[0] ? -1 : 0;
}

/* Linear drag frames from columns against the solve path on one mesh, the loads times scale. */
static int case_columns(interactive_table *t, const bench_options *o, interactive_case kind,
                        const char *file, int subdivisions, double scale, int runs)
{
    static path cols, solve;
    path *const p[2] = {&cols, &solve};
    const double t0 = now();
    char load[160] = "", why[200];
    double diff = -1.0;
    rig r;
    int rc = rig_load(&r, file, subdivisions, o, load, sizeof load);
    memset(&cols, 0, sizeof cols), memset(&solve, 0, sizeof solve);
    r.load = scale;
    if (rc == 0)
        rc = body_new(&r, FBF_MODE_LINEAR, FBF_STEPPING_MIDPOINT,
                      FBF_DEFAULT_REFACTOR_ITERATIONS, FBF_DEFAULT_COLUMN_CACHE_BYTES, &cols) ||
             body_new(&r, FBF_MODE_LINEAR, FBF_STEPPING_MIDPOINT,
                      FBF_DEFAULT_REFACTOR_ITERATIONS, 0, &solve) ||
             run_frames(&r, p, 2, runs, &cols, &solve, &diff);
    case_why(why, sizeof why, load, rc, p, 2);
    if (!r.order) snprintf(r.name, sizeof r.name, "%s", file ? file : "icosphere");
    row_add(t, kind, &r, "drag frame, linear, columns", "drag frame, solve path (cache 0)",
            &cols.rec, median_of(solve.rec.t, solve.rec.runs), diff, why);
    if (rc == 0 && o->quick && kind == IA_COLUMNS_LIVER)
        snprintf(t->rows[t->count - 1].note, sizeof t->rows[0].note,
                 "--quick: liver2, not liver-smooth");
    else if (rc == 0 && scale != 1.0)
        snprintf(t->rows[t->count - 1].note, sizeof t->rows[0].note,
                 "loads x%g (a sliver triangle turns inside out under gravity 0.025)", scale);
    timings_note(&t->rows[t->count - 1]);
    fprintf(stderr, "  columns, %s: %d frames, %.1f s\n", r.name, cols.rec.runs, now() - t0);
    paths_destroy(p, 2);
    rig_free(&r);
    return rc && !load[0] ? -1 : 0;
}

int bench_interactive(interactive_table *t, const bench_options *o)
{
    int rc = 0;
    t->count = 0;
    fprintf(stderr, "interactive (frames against the paths they replace):\n");
    rc |= case_drag(t, o);
    rc |= case_increment(t, o, FBF_STEPPING_MIDPOINT);
    rc |= case_increment(t, o, FBF_STEPPING_EULER);
    rc |= case_fix(t, o);
    if (o->quick)
        rc |= case_columns(t, o, IA_COLUMNS_LIVER, "liver2.obj", 0, 1.0, cheap_runs(o));
    else
        rc |= case_columns(t, o, IA_COLUMNS_LIVER, "liver-smooth.obj", 0, LIVER_SMOOTH_LOAD,
                           cheap_runs(o));
    if (!o->quick) rc |= case_columns(t, o, IA_COLUMNS_SPHERE, NULL, 5, 1.0, costly_runs(o));
    return rc;
}

/* ---------------------------------------------------------------------------------------------
 * The table, printed and as JSON, and targets h1 .. h6.
 */
void interactive_table_print(const interactive_table *t, FILE *out)
{
    int i;
    fprintf(out, "\ninteractive (issue 13): frames and increments against the paths they replace, "
                 "same run, medians\n");
    fprintf(out, "%-16s %5s %-29s %4s %10s %-35s %10s %8s %9s %6s %6s %5s\n", "mesh", "N", "path",
            "runs", "[s]", "against", "[s]", "ratio", "diff/|u|", "fact/f", "CG/f", "col/f");
    for (i = 0; i < t->count; i++) {
        const interactive_row *r = &t->rows[i];
        char diff[16] = "-";
        fprintf(out, "%-16s %5d %-29s", r->mesh, r->N, r->path);
        if (r->seconds < 0.0) {
            fprintf(out, " %4s %10s %-35s  %s\n", "-", "-", r->against, r->note);
            continue;
        }
        if (r->diff >= 0.0) snprintf(diff, sizeof diff, "%.2e", r->diff);
        fprintf(out, " %4d %10.3e %-35s %10.3e %8.3f %9s %6.2f %6.1f %5.2f%s%s\n", r->runs,
                r->seconds, r->against, r->reference, r->ratio, diff, r->factorizations,
                r->iterations, r->column_solves, r->note[0] ? "  " : "", r->note);
    }
    fprintf(out,
            "Top 10%% of z fixed, Y = 3, gamma = 1, rho = 1, gravity 0.5 -z, the def's defaults "
            "(exact volume, midpoint). A frame:\n  fbf_body_set_force on one vertex (growing "
            "by (%g, 0, %g) x the z range per frame) + fbf_body_step(b, 1) +\n  "
            "fbf_body_get_positions_f, after %d untimed frames; the paths of a row take the same "
            "frames in turn. ratio: [s] / against's\n  [s]; diff/|u|: max |x - x_against| / max "
            "|u_against| over the frames; fact/f, CG/f, col/f: the path's factorizations,\n  "
            "krylov_iterations and column_solves (fbf_step_stats) per frame.\n",
            DRAG_X, DRAG_Z, WARM_FRAMES);
}

void interactive_table_json(const interactive_table *t, FILE *f)
{
    int i;
    fprintf(f, "  \"interactive\": [");
    for (i = 0; i < t->count; i++) {
        const interactive_row *r = &t->rows[i];
        fprintf(f, "%s\n    {\"case\": \"%s\", \"mesh\": \"%s\", \"N\": %d, \"path\": ",
                i ? "," : "", CASE_NAMES[r->kind], r->mesh, r->N);
        json_string(f, r->path);
        fprintf(f, ", \"against\": ");
        json_string(f, r->against);
        fprintf(f, ", \"runs\": %d, \"s\": %.6g, \"s_against\": %.6g, \"ratio\": %.6g, "
                   "\"diff\": %.3g, \"factorizations_per_frame\": %.6g, "
                   "\"krylov_iterations_per_frame\": %.6g, \"column_solves_per_frame\": %.6g, "
                   "\"s_assembly_per_frame\": %.6g, \"s_factor_per_frame\": %.6g, "
                   "\"s_solve_per_frame\": %.6g, \"note\": ",
                r->runs, r->seconds, r->reference, r->ratio, r->diff, r->factorizations,
                r->iterations, r->column_solves, r->assembly, r->factor, r->solve);
        json_string(f, r->note);
        fputc('}', f);
    }
    fprintf(f, "]");
}

static const interactive_row *row_find(const interactive_table *t, interactive_case kind)
{
    int i;
    for (i = 0; i < t->count; i++)
        if (t->rows[i].kind == kind) return t->rows[i].seconds > 0.0 ? &t->rows[i] : NULL;
    return NULL;
}

static bench_target *target_new(bench_target *out, int *count, const char *id, double limit)
{
    bench_target *g = &out[(*count)++];
    memset(g, 0, sizeof *g);
    snprintf(g->id, sizeof g->id, "%s", id);
    g->limit = limit;
    g->verdict = -1;
    return g;
}

/* A target whose row did not run: `what` and the reason. */
static void unmeasured(const interactive_table *t, const bench_options *o, bench_target *g,
                       interactive_case kind, const char *what)
{
    const char *why = o->quick ? "not in a --quick run" : "its rows did not run";
    int i;
    for (i = 0; i < t->count; i++)
        if (t->rows[i].kind == kind && t->rows[i].note[0]) why = t->rows[i].note;
    snprintf(g->text, sizeof g->text, "%s: %.200s", what, why);
}

static void target_h1(const interactive_table *t, const bench_options *o, bench_target *out,
                      int *count)
{
    const interactive_row *lin = row_find(t, IA_NONLINEAR_VS_LINEAR);
    const interactive_row *ref = row_find(t, IA_NONLINEAR_VS_REFACTOR);
    bench_target *g = target_new(out, count, "h1", FRAME_LIMIT);
    if (!lin || !ref) {
        unmeasured(t, o, g, IA_NONLINEAR_VS_LINEAR, "nonlinear drag frame on liver2 vs the "
                   "linear frame");
        return;
    }
    g->value = lin->ratio;
    g->verdict = lin->ratio <= FRAME_LIMIT && ref->diff <= CG_SAME;
    snprintf(g->text, sizeof g->text,
             "nonlinear drag frame on %s (N = %d), CG on the factor in hand: %.3e s vs the "
             "linear frame %.3e s = %.2fx (target <= %.0fx); vs refactoring every increment "
             "%.3e s = %.3fx, max diff %.2e of |u| (same: <= %.0e); %.2f factorizations and "
             "%.1f CG iterations per frame, median of %d frames",
             lin->mesh, lin->N, lin->seconds, lin->reference, lin->ratio, FRAME_LIMIT,
             ref->reference, ref->ratio, ref->diff, CG_SAME, lin->factorizations,
             lin->iterations, lin->runs);
}

static void target_increment(const interactive_table *t, const bench_options *o,
                             bench_target *out, int *count, const char *id, int midpoint)
{
    const interactive_row *f = row_find(t, midpoint ? IA_MIDPOINT_VS_FACTOR : IA_EULER_VS_FACTOR);
    const interactive_row *ref =
        row_find(t, midpoint ? IA_MIDPOINT_VS_REFACTOR : IA_EULER_VS_REFACTOR);
    const char *stepping = midpoint ? "midpoint" : "Euler";
    bench_target *g = target_new(out, count, id, FACTOR_LIMIT);
    char what[96];
    snprintf(what, sizeof what, "nonlinear %s increment at N = 2562, CG vs one factorization",
             stepping);
    if (!f || !ref) {
        unmeasured(t, o, g, midpoint ? IA_MIDPOINT_VS_FACTOR : IA_EULER_VS_FACTOR, what);
        return;
    }
    g->value = f->ratio;
    g->verdict = f->ratio <= FACTOR_LIMIT && ref->diff <= CG_SAME;
    snprintf(g->text, sizeof g->text,
             "nonlinear %s increment at N = %d, CG: %.3e s vs one factorization %.3e s = %.3f "
             "of it, 1/%.1f (target <= 1/10); vs the refactoring increment %.3e s = %.3fx, max "
             "diff %.2e of |u| (same: <= %.0e); %.1f CG iterations, %.2f factorizations per "
             "increment, median of %d%s",
             stepping, f->N, f->seconds, f->reference, f->ratio, 1.0 / f->ratio, ref->reference,
             ref->ratio, ref->diff, CG_SAME, f->iterations, f->factorizations, f->runs,
             o->quick ? " (--quick: icosphere-642, not 2562)" : "");
}

static void target_h4(const interactive_table *t, const bench_options *o, bench_target *out,
                      int *count)
{
    const interactive_row *drag = row_find(t, IA_FIX_VS_DRAG);
    const interactive_row *ref = row_find(t, IA_FIX_VS_REFACTOR);
    const interactive_row *solve = row_find(t, IA_FIX_VS_SOLVE);
    bench_target *g = target_new(out, count, "h4", FIX_LIMIT);
    if (!drag || !ref || !solve) {
        unmeasured(t, o, g, IA_FIX_VS_DRAG, "drag frame with one new fix vs a plain drag frame");
        return;
    }
    /* the "plain step" (0.5 ms when it was written) was a solve: the reference */
    g->value = solve->ratio;
    g->verdict = solve->ratio <= FIX_LIMIT && ref->diff <= EXACT_SAME;
    snprintf(g->text, sizeof g->text,
             "linear drag frame with one new fix (fbf_body_fix + frame, constraints on the "
             "factor) on %s (N = %d): %.3e s vs a plain frame of the solve path %.3e s = %.2fx "
             "(target <= %.0fx); vs a plain drag frame by columns %.3e s = %.2fx; vs fix + "
             "fbf_body_refactor + frame %.3e s = %.3fx, max diff %.2e of |u| (same: <= %.0e); "
             "%.2f factorizations per fix frame, median of %d%s",
             drag->mesh, drag->N, drag->seconds, solve->reference, solve->ratio, FIX_LIMIT,
             drag->reference, drag->ratio, ref->reference, ref->ratio, ref->diff, EXACT_SAME,
             drag->factorizations, drag->runs, o->quick ? " (--quick: icosphere-642)" : "");
}

static void target_columns(const interactive_table *t, const bench_options *o,
                           bench_target *out, int *count, const char *id, interactive_case kind,
                           double limit)
{
    const interactive_row *r = row_find(t, kind);
    bench_target *g = target_new(out, count, id, limit);
    if (!r) {
        unmeasured(t, o, g, kind, kind == IA_COLUMNS_LIVER
                                      ? "linear drag frame from columns on liver-smooth"
                                      : "linear drag frame from columns at N = 10242");
        return;
    }
    g->value = r->seconds;
    g->verdict = r->seconds <= limit && r->diff <= EXACT_SAME;
    snprintf(g->text, sizeof g->text,
             "linear drag frame from cached columns on %s (N = %d): %.3e s (target <= %g ms) vs "
             "the solve path %.3e s = %.4f of it, 1/%.0f; max diff %.2e of |u| (same: <= %.0e); "
             "%.2f column solves per frame, median of %d%s",
             r->mesh, r->N, r->seconds, 1e3 * limit, r->reference, r->ratio, 1.0 / r->ratio,
             r->diff, EXACT_SAME, r->column_solves, r->runs,
             o->quick && kind == IA_COLUMNS_LIVER ? " (--quick: liver2, not liver-smooth)" : "");
}

int interactive_targets(const interactive_table *t, const bench_options *o, bench_target *out,
                        int count)
{
    if (count + 6 > MAX_TARGETS) return count;
    target_h1(t, o, out, &count);
    target_increment(t, o, out, &count, "h2", 1);
    target_increment(t, o, out, &count, "h3", 0);
    target_h4(t, o, out, &count);
    target_columns(t, o, out, &count, "h5", IA_COLUMNS_LIVER, LIVER_LIMIT);
    target_columns(t, o, out, &count, "h6", IA_COLUMNS_SPHERE, SPHERE_LIMIT);
    return count;
}
