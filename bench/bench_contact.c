/*
 * Section "contact" (issue 12): what an increment costs when two paddles press the body.
 *
 * The case: the icospheres of 642 and 2562 vertices (radius 1), linear mode, Y = gamma = 3,
 * rho = 0, the equator ring (|z| < 1e-9) fixed in all axes, the def's defaults otherwise (exact
 * volume, midpoint stepping, the default solver). Two PLANE tools touch the poles: the lower at
 * (0, 0, -1) with the identity rotation (solid z <= -1), the upper at (0, 0, 1) turned by the
 * quaternion (1, 0, 0, 0) (solid z >= 1). They close by SQUEEZE per plate per increment
 * (fbf_body_set_tool_pose + fbf_body_step(b, 1)) until the active vertices of both tools reach
 * each level of LEVELS, or the travel of each plate reaches MAX_TRAVEL (then the level is
 * measured at what that travel gives, once).
 *
 * At each level, with the plates moving on by PRESS per increment:
 *   pressing one untimed increment (it solves the K^-1 columns of the vertices that come into
 *            contact), then the best of PRESS_RUNS successive increments (columns known; the
 *            best, not the median: a successive increment may bring a vertex whose columns are
 *            new);
 *   first    the same increment when no contact vertex's columns are known: the fix of one ring
 *            vertex is dropped and set again (the same matrix), so the next step refactors and
 *            every column is solved anew; its wall clock minus fbf_timings.factor (it caches the
 *            columns again for what follows).
 * plain: the same body before the tools are added, a tiny force (PLAIN_FORCE more per run) on
 * its top vertex, one fbf_body_step(b, 1) after the factor is made; the best of the repeats.
 * Target g1: the pressing increment at N = 642 with about G1_LEVEL active vertices <= 5x the
 * plain increment (PASS or FAIL; a miss does not fail the run).
 * Issue 22 (the contact's columns are its own, beyond column_cache_bytes): the icosphere of
 * 10242 vertices at level G1_LEVEL only, twice: with the default column_cache_bytes (64 MiB,
 * some 90 vertices' columns; the press pins its ~100 beyond it) and with no cap (SIZE_MAX, its
 * row's mesh marked "*"). Target g2: the pressing increment there under the default cap <= 5x
 * the plain increment; target g3: under the default cap <= 3x the same press with no cap (before
 * the pins: 9.4-11.4 s against 0.121 s, the press evicting its own columns every solve). Each
 * takes some 25-40 s (the touch solves the candidates' columns, 3 solves of n = 30727 each), so
 * --quick leaves them out and their first-time increment is not run.
 *
 * Each mesh has a budget of seconds (BUDGET_642, BUDGET_2562; $FBF_BENCH_CONTACT_SECONDS sets
 * both): a squeeze increment or a level whose predicted cost (the last such increment's) would
 * overrun it is not started, and the levels left are rows with a note; a first-time increment
 * runs when its predicted cost (the last one's, at first the touch's) fits in what is left, and
 * after the mesh's first one when it is at most FIRST_SHARE of it. The touch: the first squeeze
 * increment, where the plates come into contact and the columns of every candidate (a free
 * vertex within reach of a tool) are solved.
 * --quick runs the 642 sphere at level G1_LEVEL only, 2 pressing runs.
 */
#include "bench.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define YOUNG 3.0
#define GAMMA 3.0
#define SQUEEZE 0.02        /* plate travel per squeeze increment, each plate */
#define PRESS 0.002         /* plate travel per measured increment */
#define MAX_TRAVEL 0.5      /* the deepest squeeze, each plate */
#define PLAIN_FORCE 1e-6    /* the plain increments' force step on the top vertex */
#define CONTACT_LIMIT 5.0   /* target g1: pressing / plain at N = 642 */
#define G1_LEVEL 100        /* target g1: active vertices */
#define BUDGET_642 8.0      /* seconds per mesh */
#define BUDGET_2562 22.0
#define BUDGET_10242 90.0
#define PRESS_LIMIT 5.0     /* target g2: pressing / plain at N = 10242, default cap */
#define CAP_LIMIT 3.0       /* target g3: default cap / no cap, the same press */
#define FIRST_SHARE 0.25    /* a first-time increment may take this share of what is left */

enum { PRESS_RUNS = 3, PLAIN_RUNS = 9 };

static const int LEVELS[] = {50, 100, 200, 400};
enum { LEVEL_COUNT = sizeof LEVELS / sizeof LEVELS[0] };

typedef struct contact_case {
    int subdivisions; /* icosphere-642: 3, icosphere-2562: 4, icosphere-10242: 5 */
    double budget;    /* seconds */
    size_t cap;       /* column_cache_bytes; 0: the default */
    int level;        /* the one level measured; 0: every level of LEVELS */
} contact_case;

static const contact_case CASES[] = {{3, BUDGET_642, 0, 0},
                                     {4, BUDGET_2562, 0, 0},
                                     {5, BUDGET_10242, 0, G1_LEVEL},
                                     {5, BUDGET_10242, SIZE_MAX, G1_LEVEL}};

/* The body with its two plates. */
typedef struct rig {
    fbf_body *b;
    int tool[2];       /* lower, upper */
    int ring;          /* a fixed ring vertex (its fix is toggled to forget the columns) */
    int top;           /* the vertex with the largest z (the plain increments' load) */
    double travel;     /* each plate's travel from touching */
    int active;        /* both tools' active vertices after the last step */
    int iterations;    /* active-set iterations of the last step's last contact solve */
    double last;       /* wall clock of the last squeeze increment */
    double first_cost; /* that of the last first-time increment (at first, the first touch) */
    double touch;      /* the first squeeze increment: every candidate's columns are new */
    int touch_active;  /* its active vertices */
    int firsts;        /* first-time increments measured */
    char note[160];
} rig;

/* ---------------------------------------------------------------------------------------------
 * The body and its plates.
 */
static fbf_status rig_fix_ring(rig *r, const fbf_mesh *m)
{
    fbf_status st = FBF_OK;
    int i;
    r->ring = r->top = -1;
    for (i = 0; st == FBF_OK && i < m->vertex_count; i++) {
        const double z = m->positions[3 * i + 2];
        if (fabs(z) < 1e-9) st = fbf_body_fix(r->b, i, FBF_AXIS_ALL), r->ring = i;
        if (r->top < 0 || z > m->positions[3 * r->top + 2]) r->top = i;
    }
    return st;
}

static int rig_make(rig *r, const fbf_mesh *m, size_t cap)
{
    fbf_body_def def = fbf_default_body_def();
    char err[160] = "";
    fbf_status st;
    memset(r, 0, sizeof *r);
    def.vertex_count = m->vertex_count;
    def.positions = m->positions;
    def.triangle_count = m->triangle_count;
    def.triangles = m->triangles;
    def.young[0] = def.young[1] = def.young[2] = YOUNG;
    def.surface_tension = GAMMA;
    def.density = 0.0;
    def.mode = FBF_MODE_LINEAR;
    if (cap) def.column_cache_bytes = cap;
    st = fbf_body_create_ex(&def, &r->b, err, sizeof err);
    if (st == FBF_OK) st = rig_fix_ring(r, m);
    if (st == FBF_OK && r->ring >= 0) return 0;
    if (st == FBF_OK) {
        snprintf(r->note, sizeof r->note, "create: no vertex on the equator (|z| < 1e-9)");
        return -1;
    }
    snprintf(r->note, sizeof r->note, "create: %s: %.120s", fbf_status_string(st),
             r->b ? fbf_body_last_error(r->b) : err);
    return -1;
}

static int rig_failed(rig *r, const char *what, fbf_status st)
{
    snprintf(r->note, sizeof r->note, "%s: %s: %.120s", what, fbf_status_string(st),
             fbf_body_last_error(r->b));
    return -1;
}

/* The plain increments: the tiny force on the top vertex, grown by PLAIN_FORCE per step (the
 * first step, untimed, factors), and on every other vertex a tenth of it: more loaded vertices
 * than a drag frame's columns take (0.4.0), so the increment is the solve it was when g1 was
 * set; the best of runs into *best; then back to rest. */
static int plain_increments(rig *r, int runs, double *best)
{
    double f[3] = {0.0, 0.0, 0.0};
    fbf_status st = FBF_OK;
    int k, i;
    *best = -1.0;
    for (k = 0; st == FBF_OK && k <= runs; k++) {
        double t0;
        for (i = 0; st == FBF_OK && i < fbf_body_vertex_count(r->b); i++) {
            f[2] = -PLAIN_FORCE * (k + 1) * (i == r->top ? 1.0 : 0.1);
            st = fbf_body_set_force(r->b, i, f);
        }
        if (st != FBF_OK) break;
        t0 = now();
        st = fbf_body_step(r->b, 1);
        t0 = now() - t0;
        if (k > 0 && (*best < 0.0 || t0 < *best)) *best = t0;
    }
    if (st == FBF_OK) st = fbf_body_reset(r->b);
    return st == FBF_OK ? 0 : rig_failed(r, "plain increment", st);
}

static int rig_add_plates(rig *r)
{
    fbf_tool_def t = fbf_default_tool_def();
    fbf_status st;
    t.shape = FBF_TOOL_PLANE;
    t.position[2] = -1.0;
    st = fbf_body_add_tool(r->b, &t, &r->tool[0]);
    t.position[2] = 1.0;
    t.rotation[0] = 1.0, t.rotation[3] = 0.0; /* turned about x: solid z >= 1 */
    if (st == FBF_OK) st = fbf_body_add_tool(r->b, &t, &r->tool[1]);
    return st == FBF_OK ? 0 : rig_failed(r, "add tool", st);
}

static fbf_status read_contact(rig *r)
{
    int k;
    r->active = r->iterations = 0;
    for (k = 0; k < 2; k++) {
        fbf_tool_contact c;
        fbf_status st = fbf_body_get_tool_contact(r->b, r->tool[k], &c);
        if (st != FBF_OK) return st;
        r->active += c.active_vertices;
        if (c.iterations > r->iterations) r->iterations = c.iterations;
    }
    return FBF_OK;
}

/* Both plates on by dz, one increment; *seconds its wall clock, *t its fbf_timings. */
static int press(rig *r, double dz, double *seconds, fbf_timings *t)
{
    static const double identity[4] = {0.0, 0.0, 0.0, 1.0}, turned[4] = {1.0, 0.0, 0.0, 0.0};
    const double lower[3] = {0.0, 0.0, -1.0 + r->travel + dz};
    const double upper[3] = {0.0, 0.0, 1.0 - r->travel - dz};
    fbf_status st = fbf_body_set_tool_pose(r->b, r->tool[0], lower, identity);
    double t0;
    if (st == FBF_OK) st = fbf_body_set_tool_pose(r->b, r->tool[1], upper, turned);
    if (st != FBF_OK) return rig_failed(r, "tool pose", st);
    t0 = now();
    st = fbf_body_step(r->b, 1);
    *seconds = now() - t0;
    if (st == FBF_OK) st = fbf_body_get_timings(r->b, t);
    if (st == FBF_OK) st = read_contact(r);
    if (st != FBF_OK) return rig_failed(r, "pressing increment", st);
    r->travel += dz;
    return 0;
}

/* Drops the ring vertex's fix and sets it again: the matrix is the same, but the next step
 * factors it anew, so no column of K^-1 is known. */
static int forget_columns(rig *r)
{
    fbf_status st = fbf_body_fix(r->b, r->ring, 0u);
    if (st == FBF_OK) st = fbf_body_fix(r->b, r->ring, FBF_AXIS_ALL);
    return st == FBF_OK ? 0 : rig_failed(r, "fix", st);
}

/* ---------------------------------------------------------------------------------------------
 * Rows.
 */
static contact_row *row_new(contact_table *t, int N, int level, double plain, size_t cap)
{
    contact_row *row = &t->rows[t->count++];
    memset(row, 0, sizeof *row);
    snprintf(row->mesh, sizeof row->mesh, "icosphere-%d%s", N, cap == SIZE_MAX ? "*" : "");
    row->unlimited = cap == SIZE_MAX;
    row->N = N;
    row->level = level;
    row->plain = plain;
    row->first = row->pressing = -1.0;
    return row;
}

/* One untimed increment (it solves the columns of the vertices that come into contact), then
 * runs timed ones: the best into the row. */
static int measure_pressing(rig *r, contact_row *row, int runs)
{
    fbf_timings tm;
    double s;
    int k;
    if (press(r, PRESS, &s, &tm) != 0) return -1;
    for (k = 0; k < runs; k++) {
        if (press(r, PRESS, &s, &tm) != 0) return -1;
        if (row->runs++ == 0 || s < row->pressing) {
            row->pressing = s;
            row->solve = tm.solve;
            row->active = r->active;
            row->iterations = r->iterations;
        }
    }
    row->travel = r->travel;
    row->ratio = row->pressing / row->plain;
    return 0;
}

/* The same increment with no column known (it caches them again for what follows). */
static int measure_first(rig *r, contact_row *row)
{
    fbf_timings tm;
    double s;
    if (forget_columns(r) != 0 || press(r, PRESS, &s, &tm) != 0) return -1;
    row->first = s - tm.factor;
    row->first_active = r->active;
    row->saves = row->first / row->pressing;
    row->travel = r->travel;
    r->first_cost = s;
    r->firsts++;
    return 0;
}

/* Squeezes until the level's active vertices or MAX_TRAVEL; 1: there, 0: the budget ends first
 * (r->note says where), -1: failed (r->note says why). *spent accumulates the squeeze's seconds;
 * the first increment that touches is the estimate of a first-time increment. */
static int squeeze_to(rig *r, int level, double deadline, double *spent)
{
    while (r->active < level && r->travel < MAX_TRAVEL - 1e-12) {
        const double dz = fmin(SQUEEZE, MAX_TRAVEL - r->travel);
        fbf_timings tm;
        if (now() + r->last > deadline) {
            snprintf(r->note, sizeof r->note, "over the budget at travel %.3f, %d active (a "
                     "squeeze increment %.2f s)", r->travel, r->active, r->last);
            return 0;
        }
        if (press(r, dz, &r->last, &tm) != 0) return -1;
        if (r->touch <= 0.0) r->touch = r->first_cost = r->last, r->touch_active = r->active;
        *spent += r->last;
    }
    return 1;
}

/* The level's row says why it stopped, r->note what the levels left say. */
static int level_over(rig *r, contact_row *row, const char *prefix)
{
    snprintf(row->note, sizeof row->note, "%s%.120s", prefix, r->note);
    snprintf(r->note, sizeof r->note, "not run: over the budget");
    return 1;
}

static int level_failed(rig *r, contact_row *row)
{
    snprintf(row->note, sizeof row->note, "%s", r->note);
    snprintf(r->note, sizeof r->note, "not run: the level before failed");
    row->pressing = -1.0;
    return -1;
}

/* The level: squeeze, then measure (or a row with the reason it was not). Nonzero: stop. */
static int run_level(contact_table *t, rig *r, int level, double plain, double deadline,
                     int runs, size_t cap)
{
    contact_row *row = row_new(t, fbf_body_vertex_count(r->b), level, plain, cap);
    double spent = 0.0, predicted;
    int there = squeeze_to(r, level, deadline, &spent);
    row->squeeze = spent;
    row->touch = r->touch;
    row->touch_active = r->touch_active;
    if (there < 0) return level_failed(r, row);
    if (there == 0) return level_over(r, row, "");
    predicted = (runs + 1.0) * r->last;
    if (now() + predicted > deadline) {
        snprintf(r->note, sizeof r->note, "%d active at travel %.3f, predicted %.1f s",
                 r->active, r->travel, predicted);
        return level_over(r, row, "over the budget: ");
    }
    if (measure_pressing(r, row, runs) != 0) return level_failed(r, row);
    if (row->N > 2562) /* every column solved again: tens of seconds */
        snprintf(row->note, sizeof row->note, "first: not run at this size");
    else if (r->first_cost > (r->firsts ? FIRST_SHARE : 1.0) * (deadline - now()))
        snprintf(row->note, sizeof row->note, "first: not run, predicted %.1f s of the %.1f s "
                 "left", r->first_cost, deadline - now());
    else if (measure_first(r, row) != 0)
        return level_failed(r, row);
    if (row->active >= level) return 0;
    snprintf(row->note, sizeof row->note, "travel %.2f gives %d of %d", MAX_TRAVEL, row->active,
             level);
    snprintf(r->note, sizeof r->note, "not run: travel %.2f reached", MAX_TRAVEL);
    return 1;
}

static double budget_of(const contact_case *c)
{
    const char *s = getenv("FBF_BENCH_CONTACT_SECONDS");
    const double v = s ? atof(s) : 0.0;
    return v > 0.0 ? v : c->budget;
}

/* The remaining levels after `from` as rows with a note. */
static void rows_left(contact_table *t, const contact_case *c, int N, int from, double plain,
                      const char *why)
{
    int l;
    for (l = from; l < LEVEL_COUNT && t->count < MAX_CONTACT_ROWS; l++)
        if (!c->level || LEVELS[l] == c->level)
            snprintf(row_new(t, N, LEVELS[l], plain, c->cap)->note, sizeof t->rows[0].note, "%s",
                     why);
}

static int run_case(contact_table *t, const contact_case *c, const bench_options *o)
{
    const double t0 = now(), deadline = t0 + budget_of(c);
    const int runs = o->quick ? 2 : o->repeats < PRESS_RUNS ? o->repeats : PRESS_RUNS;
    fbf_mesh m;
    rig r;
    double plain = -1.0;
    int l, rc = 0, stop = 0;
    if (fbf_mesh_icosphere(c->subdivisions, 1.0, NULL, &m) != FBF_OK) return -1;
    if (rig_make(&r, &m, c->cap) != 0 ||
        plain_increments(&r, o->repeats > PLAIN_RUNS ? o->repeats : PLAIN_RUNS, &plain) != 0 ||
        rig_add_plates(&r) != 0) {
        rows_left(t, c, m.vertex_count, 0, plain, r.note);
        rc = -1;
    }
    for (l = 0; rc == 0 && !stop && l < LEVEL_COUNT && t->count < MAX_CONTACT_ROWS; l++) {
        if ((o->quick || c->level) && LEVELS[l] != G1_LEVEL) continue;
        stop = run_level(t, &r, LEVELS[l], plain, deadline, runs, c->cap);
        if (stop < 0) rc = -1;
        if (stop && !o->quick) rows_left(t, c, m.vertex_count, l + 1, plain, r.note);
    }
    fprintf(stderr, "  icosphere-%d: travel %.3f, %d active, %.1f s\n", m.vertex_count,
            r.travel, r.active, now() - t0);
    fbf_body_destroy(r.b);
    fbf_mesh_free(&m);
    return rc;
}

int bench_contact(contact_table *t, const bench_options *o)
{
    size_t k;
    int rc = 0;
    t->count = 0;
    fprintf(stderr, "contact (two plates squeezing a sphere):\n");
    for (k = 0; k < sizeof CASES / sizeof CASES[0]; k++) {
        if (o->quick && CASES[k].subdivisions != 3) continue;
        rc |= run_case(t, &CASES[k], o);
    }
    return rc;
}

/* ---------------------------------------------------------------------------------------------
 * The table, printed and as JSON, and target g1.
 */
static void row_print(const contact_row *r, FILE *out)
{
    char first[16] = "-", saves[16] = "-";
    fprintf(out, "%-16s %5d %5d", r->mesh, r->N, r->level);
    if (r->pressing < 0.0) {
        fprintf(out, " %6s  %s\n", "-", r->note);
        return;
    }
    if (r->first >= 0.0) {
        snprintf(first, sizeof first, "%.4e", r->first);
        snprintf(saves, sizeof saves, "%.1f", r->saves);
    }
    fprintf(out, " %6.3f %6d %5d %11.4e %4d %11.4e %8.1f %11s %7s %8.2f%s%s\n", r->travel,
            r->active, r->iterations, r->plain, r->runs, r->pressing, r->ratio, first, saves,
            r->squeeze, r->note[0] ? "  " : "", r->note);
}

void contact_table_print(const contact_table *t, FILE *out)
{
    int i;
    fprintf(out, "\ncontact (issue 12): two plates squeezing the sphere, linear mode, plate travel "
                 "%g per measured increment\n", PRESS);
    fprintf(out, "%-16s %5s %5s %6s %6s %5s %11s %4s %11s %8s %11s %7s %8s\n", "mesh", "N",
            "level", "travel", "active", "iter", "plain [s]", "runs", "press [s]", "x plain",
            "first [s]", "x press", "sqz [s]");
    for (i = 0; i < t->count; i++) row_print(&t->rows[i], out);
    for (i = 0; i < t->count; i++)
        if ((i == 0 || t->rows[i].N != t->rows[i - 1].N) && t->rows[i].touch > 0.0)
            fprintf(out, "%s: the touch (travel %.3f, %d active, every candidate's columns new): "
                    "%.4e s = %.0fx plain\n", t->rows[i].mesh, SQUEEZE, t->rows[i].touch_active,
                    t->rows[i].touch, t->rows[i].touch / t->rows[i].plain);
    fprintf(out, "icosphere-10242*: column_cache_bytes = SIZE_MAX (no cap); the others the "
                 "default (64 MiB).\n");
    fprintf(out,
            "Equator ring fixed, Y = gamma = 3, rho = 0, exact volume + midpoint, default solver. "
            "travel: each plate's, from\n  touching; active: both plates' active vertices "
            "(fbf_tool_contact); iter: active-set iterations of the\n  increment's last contact "
            "solve; plain: best fbf_body_step(1) of the body without tools (a tiny\n  force); "
            "press: best of `runs` pressing increments with the contact vertices' K^-1 columns "
            "known;\n  first: the same increment with no column known (refactored, factor time "
            "not counted); sqz: the\n  squeeze increments from the level before.\n");
}

void contact_table_json(const contact_table *t, FILE *f)
{
    int i;
    fprintf(f, "  \"contact\": [");
    for (i = 0; i < t->count; i++) {
        const contact_row *r = &t->rows[i];
        fprintf(f, "%s\n    {\"mesh\": \"%s\", \"N\": %d, \"level\": %d, \"travel\": %.6g, "
                   "\"active\": %d, \"iterations\": %d, \"runs\": %d, \"s_plain\": %.6g, "
                   "\"s_pressing\": %.6g, \"s_pressing_solve\": %.6g, \"ratio_plain\": %.6g, "
                   "\"s_first\": %.6g, \"first_active\": %d, \"ratio_first\": %.6g, "
                   "\"s_squeeze\": %.6g, \"s_touch\": %.6g, \"touch_active\": %d, "
                   "\"unlimited_cache\": %d, \"note\": ",
                i ? "," : "", r->mesh, r->N, r->level, r->travel, r->active, r->iterations,
                r->runs, r->plain, r->pressing, r->solve, r->ratio, r->first, r->first_active,
                r->saves, r->squeeze, r->touch, r->touch_active, r->unlimited);
        json_string(f, r->note);
        fputc('}', f);
    }
    fprintf(f, "]");
}

/* The measured row of mesh size N at level G1_LEVEL, with or without the cache's cap. */
static const contact_row *level_row(const contact_table *t, int N, int unlimited)
{
    int i;
    for (i = 0; i < t->count; i++)
        if (t->rows[i].N == N && t->rows[i].level == G1_LEVEL &&
            t->rows[i].unlimited == unlimited)
            return &t->rows[i];
    return NULL;
}

static int measured_row(const contact_row *r) { return r && r->pressing > 0.0 && r->plain > 0.0; }

static bench_target *target_start(bench_target *out, int count, const char *id, double limit)
{
    bench_target *g = &out[count];
    memset(g, 0, sizeof *g);
    snprintf(g->id, sizeof g->id, "%s", id);
    g->limit = limit;
    g->verdict = -1;
    return g;
}

static int g1_target(const contact_table *t, const bench_options *o, bench_target *out,
                     int count)
{
    const contact_row *r = level_row(t, 642, 0);
    bench_target *g = target_start(out, count, "g1", CONTACT_LIMIT);
    char first[96] = "with no column known: not measured";
    if (!measured_row(r)) {
        snprintf(g->text, sizeof g->text, "pressing paddle increment at N = 642 with ~%d contact "
                 "vertices vs a plain linear increment: %.160s", G1_LEVEL,
                 r && r->note[0] ? r->note : "its row did not run");
        return count + 1;
    }
    if (r->first >= 0.0)
        snprintf(first, sizeof first, "with no column known %.3e s (%.1fx the cached one)",
                 r->first, r->saves);
    g->value = r->ratio;
    g->verdict = r->ratio <= CONTACT_LIMIT;
    snprintf(g->text, sizeof g->text,
             "pressing paddle increment at N = 642 with %d active vertices, columns known: "
             "%.3e s vs a plain linear increment %.3e s = %.1fx (target <= %.0fx); the same "
             "increment %s; %d active-set iterations; best of %d runs%s",
             r->active, r->pressing, r->plain, r->ratio, CONTACT_LIMIT, first, r->iterations,
             r->runs, o->quick ? " (--quick)" : "");
    return count + 1;
}

/* g2: the press at N = 10242 under the default cap vs a plain increment; g3: vs the same press
 * with no cap. */
static int large_targets(const contact_table *t, const bench_options *o, bench_target *out,
                         int count)
{
    const contact_row *r = level_row(t, 10242, 0), *u = level_row(t, 10242, 1);
    bench_target *g = target_start(out, count, "g2", PRESS_LIMIT);
    const char *why = o->quick ? "not in a --quick run" : r && r->note[0] ? r->note
                                                                         : "its row did not run";
    if (!measured_row(r))
        snprintf(g->text, sizeof g->text, "pressing increment at N = 10242 (~%d active, default "
                 "column_cache_bytes) vs a plain increment: %.160s", G1_LEVEL, why);
    else {
        g->value = r->ratio;
        g->verdict = r->ratio <= PRESS_LIMIT;
        snprintf(g->text, sizeof g->text, "pressing increment at N = 10242 with %d active "
                 "vertices, default column_cache_bytes: %.3e s vs a plain increment %.3e s = "
                 "%.1fx (target <= %.0fx); best of %d runs", r->active, r->pressing, r->plain,
                 r->ratio, PRESS_LIMIT, r->runs);
    }
    if (count + 1 >= MAX_TARGETS) return count + 1;
    g = target_start(out, count + 1, "g3", CAP_LIMIT);
    if (!measured_row(r) || !measured_row(u))
        snprintf(g->text, sizeof g->text, "the press at N = 10242 under the default cap vs no "
                 "cap: %.160s", measured_row(r) && u && u->note[0] ? u->note : why);
    else {
        g->value = r->pressing / u->pressing;
        g->verdict = g->value <= CAP_LIMIT;
        snprintf(g->text, sizeof g->text, "the press at N = 10242 (%d active) under the default "
                 "column_cache_bytes %.3e s vs with no cap (%d active) %.3e s = %.2fx (target "
                 "<= %.0fx)", r->active, r->pressing, u->active, u->pressing, g->value,
                 CAP_LIMIT);
    }
    return count + 2;
}

int contact_targets(const contact_table *t, const bench_options *o, bench_target *out,
                    int count)
{
    if (count >= MAX_TARGETS) return count;
    count = g1_target(t, o, out, count);
    return count >= MAX_TARGETS ? count : large_targets(t, o, out, count);
}
