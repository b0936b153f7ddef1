/*
 * Section "steps" (issue 11): what one increment costs by volume and stepping scheme.
 *
 * The case is the solvers' sphere (bench_solvers.c) on the icospheres of 642 and 2562 vertices:
 * radius 1, the cap z >= 0.8 fixed, Y = gamma = 3, rho = 1, the default solver, gravity 0 -> -10 z
 * over one fbf_body_step of K increments; in linear and in nonlinear mode, with four schemes:
 *   plain    FBF_VOLUME_PAPER + FBF_STEPPING_EULER (the paper's increment, one solve)
 *   exact    FBF_VOLUME_EXACT + FBF_STEPPING_EULER (+ the volume Newton)
 *   midpoint FBF_VOLUME_PAPER + FBF_STEPPING_MIDPOINT (predictor + corrector)
 *   default  FBF_VOLUME_EXACT + FBF_STEPPING_MIDPOINT (the library's defaults)
 * K is chosen per mesh and mode so that the plain step takes at least MIN_SECONDS, and the four
 * schemes run the same K. In linear mode each scheme's body first takes one untimed 1-increment
 * step (it factors the rest shape there, once); then a timed run is fbf_body_reset, the gravity
 * target and fbf_body_step(K). The schemes run in turn, one run each per round, for up to 3
 * rounds (--repeats) within MODE_BUDGET, and the figure is the best of the runs' step / K (the
 * interleaving and the best make the ratios robust to a busy machine).
 * fbf_body_get_stats gives the volume iterations and factorizations per increment and the
 * volume error after the step. Targets f1, f2: exact volume <= 1.5x the plain increment in linear
 * mode at N = 642 and 2562 (PASS or FAIL like the others; a miss does not fail the run).
 * --quick runs the 642 sphere only, one run per scheme of at least QUICK_SECONDS.
 */
#include "bench.h"

#include <string.h>

#define YOUNG 3.0
#define GAMMA 3.0
#define RHO 1.0
#define GRAVITY 10.0
#define MIN_SECONDS 0.2     /* a timed step of the plain scheme lasts at least this */
#define QUICK_SECONDS 0.05  /* the same in a --quick run (one run per scheme) */
#define MODE_BUDGET 20.0    /* seconds the timed rounds of one mesh and mode may take */
#define EXACT_LIMIT 1.5     /* target f: exact / plain, linear mode */

enum { MAX_K = 4096, MAX_STEP_RUNS = 3 };

typedef struct scheme {
    const char *name;
    fbf_volume volume;
    fbf_stepping stepping;
} scheme;

static const scheme SCHEMES[STEP_SCHEMES] = {
    {"plain", FBF_VOLUME_PAPER, FBF_STEPPING_EULER},
    {"exact", FBF_VOLUME_EXACT, FBF_STEPPING_EULER},
    {"midpoint", FBF_VOLUME_PAPER, FBF_STEPPING_MIDPOINT},
    {"default", FBF_VOLUME_EXACT, FBF_STEPPING_MIDPOINT},
};

typedef struct step_case {
    int subdivisions; /* icosphere-642: 3, icosphere-2562: 4 */
    int quick;        /* part of --quick */
} step_case;

static const step_case CASES[] = {{3, 1}, {4, 0}};

static const char *mode_name(fbf_mode m) { return m == FBF_MODE_LINEAR ? "linear" : "nonlinear"; }

/* ---------------------------------------------------------------------------------------------
 * One body, one timed step.
 */
static fbf_status body_make(const fbf_mesh *m, fbf_mode mode, const scheme *s, fbf_body **out,
                            char *err, size_t size)
{
    fbf_body_def def = fbf_default_body_def();
    fbf_status st;
    int i;
    def.vertex_count = m->vertex_count;
    def.positions = m->positions;
    def.triangle_count = m->triangle_count;
    def.triangles = m->triangles;
    def.young[0] = def.young[1] = def.young[2] = YOUNG;
    def.surface_tension = GAMMA;
    def.density = RHO;
    def.mode = mode;
    def.volume = s->volume;
    def.stepping = s->stepping;
    st = fbf_body_create_ex(&def, out, err, size);
    for (i = 0; st == FBF_OK && i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] >= 0.8 - 1e-9) st = fbf_body_fix(*out, i, FBF_AXIS_ALL);
    return st;
}

/* From rest, gravity 0 -> -GRAVITY z in K increments; *seconds = the step's wall clock. */
static fbf_status timed_step(fbf_body *b, int K, double *seconds, fbf_step_stats *stats)
{
    const double g[3] = {0.0, 0.0, -GRAVITY};
    fbf_status st = fbf_body_reset(b);
    double t0;
    if (st == FBF_OK) st = fbf_body_set_acceleration(b, g);
    if (st != FBF_OK) return st;
    t0 = now();
    st = fbf_body_step(b, K);
    *seconds = now() - t0;
    if (st == FBF_OK) st = fbf_body_get_stats(b, stats);
    return st;
}

/* A body of the scheme, made and, in linear mode, factored by an untimed 1-increment step; or
 * NULL with the reason in note. */
static fbf_body *ready_body(const fbf_mesh *m, fbf_mode mode, const scheme *s, char *note,
                            size_t size)
{
    fbf_body *b = NULL;
    fbf_step_stats stats;
    double seconds;
    char err[160] = "";
    fbf_status st = body_make(m, mode, s, &b, err, sizeof err);
    if (st == FBF_OK && mode == FBF_MODE_LINEAR) st = timed_step(b, 1, &seconds, &stats);
    if (st == FBF_OK) return b;
    snprintf(note, size, "failed: %s: %.120s", fbf_status_string(st),
             b ? fbf_body_last_error(b) : err);
    fbf_body_destroy(b);
    return NULL;
}

/* The K for which the plain scheme's body b steps for at least MIN_SECONDS (QUICK_SECONDS), at
 * most MAX_K; 0 with a note on failure. */
static int calibrate(fbf_body *b, const bench_options *o, char *note, size_t size)
{
    const double least = o->quick ? QUICK_SECONDS : MIN_SECONDS;
    fbf_step_stats stats;
    double seconds = 0.0;
    int K = 1;
    fbf_status st;
    while ((st = timed_step(b, K, &seconds, &stats)) == FBF_OK && seconds < least && K < MAX_K) {
        const double grow = seconds > 0.0 ? 1.25 * least / seconds : 16.0;
        const int next = grow < 2.0 ? 2 * K : grow > 16.0 ? 16 * K : (int)(grow * K) + 1;
        K = next < MAX_K ? next : MAX_K;
    }
    if (st == FBF_OK) return K;
    snprintf(note, size, "failed: %s: %.120s", fbf_status_string(st), fbf_body_last_error(b));
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * Rows.
 */
static step_row *row_new(step_table *t, const fbf_mesh *m, fbf_mode mode, step_scheme s)
{
    step_row *r = &t->rows[t->count++];
    memset(r, 0, sizeof *r);
    snprintf(r->mesh, sizeof r->mesh, "icosphere-%d", m->vertex_count);
    r->N = m->vertex_count;
    r->mode = mode;
    r->scheme = s;
    r->per_increment = -1.0;
    return r;
}

/* One timed step of each scheme's body in turn (so that a busy moment of the machine falls on
 * all four alike), keeping the fastest in its row; *spent += their seconds. A body that fails is
 * destroyed (b[s] = NULL, the note says why) and the result is nonzero. */
static int one_round(fbf_body **b, step_row *const *r, double *spent)
{
    int s, rc = 0;
    for (s = 0; s < STEP_SCHEMES; s++) {
        fbf_step_stats stats;
        double seconds;
        fbf_status st;
        if (!b[s]) continue;
        if ((st = timed_step(b[s], r[s]->increments, &seconds, &stats)) != FBF_OK) {
            snprintf(r[s]->note, sizeof r[s]->note, "failed: %s: %.120s", fbf_status_string(st),
                     fbf_body_last_error(b[s]));
            r[s]->per_increment = -1.0;
            fbf_body_destroy(b[s]);
            b[s] = NULL;
            rc = -1;
            continue;
        }
        *spent += seconds;
        seconds /= r[s]->increments;
        if (r[s]->runs++ == 0 || seconds < r[s]->per_increment) r[s]->per_increment = seconds;
        r[s]->volume_iterations = (double)stats.volume_iterations / stats.increments;
        r[s]->refactorizations = (double)stats.refactorizations / stats.increments;
        r[s]->volume_error = stats.volume_error;
    }
    return rc;
}

static void ratios(step_row *const *r)
{
    int s;
    for (s = 0; s < STEP_SCHEMES && r[STEP_PLAIN]->per_increment > 0.0; s++)
        if (r[s]->per_increment > 0.0)
            r[s]->ratio = r[s]->per_increment / r[STEP_PLAIN]->per_increment;
}

/* The four schemes on one mesh and mode: K from the plain scheme, then up to `runs` rounds
 * within MODE_BUDGET; nonzero when one failed. */
static int run_mode(step_table *t, const fbf_mesh *m, fbf_mode mode, const bench_options *o)
{
    const int runs = o->quick ? 1 : o->repeats < MAX_STEP_RUNS ? o->repeats : MAX_STEP_RUNS;
    const double t0 = now();
    fbf_body *b[STEP_SCHEMES];
    step_row *r[STEP_SCHEMES];
    double spent = 0.0;
    int s, k, K = 0, rc = 0;
    if (t->count + STEP_SCHEMES > MAX_STEP_ROWS) return -1;
    for (s = 0; s < STEP_SCHEMES; s++) {
        r[s] = row_new(t, m, mode, (step_scheme)s);
        b[s] = ready_body(m, mode, &SCHEMES[s], r[s]->note, sizeof r[s]->note);
        rc |= b[s] ? 0 : -1;
    }
    if (b[STEP_PLAIN]) K = calibrate(b[STEP_PLAIN], o, r[STEP_PLAIN]->note, sizeof r[0]->note);
    for (s = 0; s < STEP_SCHEMES; s++) r[s]->increments = K;
    for (k = 0; K > 0 && k < runs && (k == 0 || spent + spent / k <= MODE_BUDGET); k++)
        rc |= one_round(b, r, &spent);
    for (s = 0; s < STEP_SCHEMES; s++) {
        if (K == 0 && !r[s]->note[0])
            snprintf(r[s]->note, sizeof r[s]->note, "not run: the plain scheme failed");
        fbf_body_destroy(b[s]);
    }
    ratios(r);
    fprintf(stderr, "  icosphere-%-6d %-9s K = %d, %.1f s\n", m->vertex_count, mode_name(mode), K,
            now() - t0);
    return K > 0 ? rc : -1;
}

int bench_steps(step_table *t, const bench_options *o)
{
    size_t k;
    int rc = 0;
    t->count = 0;
    fprintf(stderr, "steps (the four schemes of an increment):\n");
    for (k = 0; k < sizeof CASES / sizeof CASES[0]; k++) {
        fbf_mesh m;
        if (o->quick && !CASES[k].quick) continue;
        if (fbf_mesh_icosphere(CASES[k].subdivisions, 1.0, NULL, &m) != FBF_OK) {
            fprintf(stderr, "steps: icosphere %d failed\n", CASES[k].subdivisions);
            rc = -1;
            continue;
        }
        rc |= run_mode(t, &m, FBF_MODE_LINEAR, o);
        rc |= run_mode(t, &m, FBF_MODE_NONLINEAR, o);
        fbf_mesh_free(&m);
    }
    return rc;
}

/* ---------------------------------------------------------------------------------------------
 * The table, printed and as JSON, and target f.
 */
const char *step_scheme_name(step_scheme s)
{
    return s >= 0 && s < STEP_SCHEMES ? SCHEMES[s].name : "?";
}

void step_table_print(const step_table *t, FILE *out)
{
    int i;
    fprintf(out, "\nsteps (issue 11): one increment by volume and stepping scheme, gravity 0 -> "
                 "-%g z in K increments\n", GRAVITY);
    fprintf(out, "%-15s %5s %-9s %5s %4s %-9s %12s %7s %9s %9s %10s\n", "mesh", "N", "mode", "K",
            "runs", "scheme", "[s/incr]", "x plain", "vol it/i", "factor/i", "dV/V0");
    for (i = 0; i < t->count; i++) {
        const step_row *r = &t->rows[i];
        if (i > 0 && (r->N != t->rows[i - 1].N || r->mode != t->rows[i - 1].mode))
            fputc('\n', out);
        fprintf(out, "%-15s %5d %-9s %5d %4d %-9s", r->mesh, r->N, mode_name(r->mode),
                r->increments, r->runs, step_scheme_name(r->scheme));
        if (r->per_increment < 0.0) {
            fprintf(out, " %12s  %s\n", "-", r->note);
            continue;
        }
        fprintf(out, " %12.4e %7.2f %9.2f %9.2f %10.2e\n", r->per_increment, r->ratio,
                r->volume_iterations, r->refactorizations, r->volume_error);
    }
    fprintf(out,
            "plain: FBF_VOLUME_PAPER + FBF_STEPPING_EULER; exact: VOLUME_EXACT + EULER; "
            "midpoint: VOLUME_PAPER + STEPPING_MIDPOINT;\n  default: EXACT + MIDPOINT. Cap "
            "z >= 0.8 fixed, Y = gamma = 3, rho = 1, default solver.\n"
            "[s/incr]: best over `runs` of fbf_body_step(K) / K from rest (linear mode's one "
            "factorization not counted);\n  x plain: its ratio to the plain scheme's on the same "
            "mesh and mode; vol it/i, factor/i: fbf_step_stats'\n  volume_iterations and "
            "refactorizations per increment; dV/V0: its volume_error after the step.\n");
}

void step_table_json(const step_table *t, FILE *f)
{
    int i;
    fprintf(f, "  \"steps\": [");
    for (i = 0; i < t->count; i++) {
        const step_row *r = &t->rows[i];
        fprintf(f, "%s\n    {\"mesh\": \"%s\", \"N\": %d, \"mode\": \"%s\", \"scheme\": \"%s\", "
                   "\"increments\": %d, \"runs\": %d, \"s_per_increment\": %.6g, "
                   "\"ratio_plain\": %.6g, \"volume_iterations_per_increment\": %.6g, "
                   "\"refactorizations_per_increment\": %.6g, \"volume_error\": %.3g, \"note\": ",
                i ? "," : "", r->mesh, r->N, mode_name(r->mode), step_scheme_name(r->scheme),
                r->increments, r->runs, r->per_increment, r->ratio, r->volume_iterations,
                r->refactorizations, r->volume_error);
        json_string(f, r->note);
        fputc('}', f);
    }
    fprintf(f, "]");
}

static const step_row *step_find(const step_table *t, int N, fbf_mode mode, step_scheme s)
{
    int i;
    for (i = 0; i < t->count; i++)
        if (t->rows[i].N == N && t->rows[i].mode == mode && t->rows[i].scheme == s)
            return t->rows[i].per_increment > 0.0 ? &t->rows[i] : NULL;
    return NULL;
}

/* Target f<id>: exact volume (EXACT + EULER) <= 1.5x the plain increment, linear mode, at N. */
static void target_exact(const step_table *t, const bench_options *o, bench_target *g,
                         const char *id, int N)
{
    const step_row *a = step_find(t, N, FBF_MODE_LINEAR, STEP_PLAIN);
    const step_row *b = step_find(t, N, FBF_MODE_LINEAR, STEP_EXACT);
    const step_row *d = step_find(t, N, FBF_MODE_LINEAR, STEP_DEFAULT);
    memset(g, 0, sizeof *g);
    snprintf(g->id, sizeof g->id, "%s", id);
    g->limit = EXACT_LIMIT;
    g->verdict = a && b ? b->ratio <= EXACT_LIMIT : -1;
    if (!a || !b) {
        snprintf(g->text, sizeof g->text, "exact volume vs the plain increment, linear mode, at "
                 "N = %d: %s", N, o->quick ? "not in a --quick run" : "its rows did not run");
        return;
    }
    g->value = b->ratio;
    snprintf(g->text, sizeof g->text,
             "exact volume (EXACT + EULER) per linear-mode increment at N = %d: %.3e s vs the "
             "plain increment (PAPER + EULER) %.3e s = %.2fx (target <= %.1fx), %.2f volume "
             "iterations per increment; the default (EXACT + MIDPOINT) %.2fx%s",
             N, b->per_increment, a->per_increment, b->ratio, EXACT_LIMIT, b->volume_iterations,
             d ? d->ratio : 0.0, o->quick ? " (--quick: one short run each)" : "");
}

int step_targets(const step_table *t, const bench_options *o, bench_target *out, int count)
{
    if (count + 2 > MAX_TARGETS) return count;
    target_exact(t, o, &out[count], "f1", 642);
    target_exact(t, o, &out[count + 1], "f2", 2562);
    return count + 2;
}
