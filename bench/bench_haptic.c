/*
 * Section "haptic" (issue 22): what a haptic tick costs (fbf_haptic_force, fiberfluid.h
 * "Haptics"), against a plain linear increment of the same body (one back-substitution of its
 * factor) measured in the same run.
 *
 * The case: the icospheres of 642 and 10242 vertices (--quick: 642 only), radius 1, linear mode,
 * Y = gamma = 3, rho = 0, the cap z >= 0.8 fixed, the defaults otherwise (exact volume,
 * midpoint stepping, the default solver and column cache). A PLANE tool (solid below its z)
 * rises under the bottom pole by SQUEEZE per increment until it pushes HAPTIC_LEVEL vertices;
 * then fbf_body_haptic_begin, and TICKS ticks with the plate wobbling by WOBBLE about that
 * height (rows join and leave at the patch's rim), a sync every SYNC_EVERY ticks (a 1 kHz device
 * and a 60 Hz picture). Reported: the tick's median, 99th percentile and largest, the sync's
 * median (a step and the new model), the rows, and the tick over the plain increment; then a
 * quarter as many ticks that also ask for the torque (its median: "+torque").
 * Target h7: the median tick with ~100 active contacts <= 20 microseconds at N = 642 and at
 * N = 10242 (the same cost: it does not depend on N).
 */
#include "bench.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define HAPTIC_LEVEL 100      /* active vertices of the press */
#define SQUEEZE 0.01          /* plate travel per increment until then */
#define MAX_TRAVEL 1.0
#define WOBBLE 0.002          /* the plate's motion about the press, during the ticks */
#define TICK_LIMIT 20e-6      /* target h7, seconds */
enum { TICKS = 20000, SYNC_EVERY = 16, PLAIN_RUNS = 5 };

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static fbf_body *haptic_body(int subdivisions, fbf_mesh *m)
{
    fbf_body_def def;
    fbf_body *b = NULL;
    int i;
    if (fbf_mesh_icosphere(subdivisions, 1.0, NULL, m) != FBF_OK) return NULL;
    def = fbf_default_body_def();
    def.vertex_count = m->vertex_count, def.positions = m->positions;
    def.triangle_count = m->triangle_count, def.triangles = m->triangles;
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 3.0;
    def.density = 0.0;
    if (fbf_body_create(&def, &b) != FBF_OK) return NULL;
    for (i = 0; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] >= 0.8 - 1e-9) fbf_body_fix(b, i, FBF_AXIS_ALL);
    return b;
}

/* The best of PLAIN_RUNS linear increments with a tiny force on the lowest vertex. */
static double plain_increment(fbf_body *b, int lowest)
{
    double best = HUGE_VAL;
    int r;
    for (r = 0; r <= PLAIN_RUNS; r++) { /* the first one factors */
        const double f[3] = {0.0, 0.0, 1e-6 * (r + 1)};
        double t0;
        fbf_body_set_force(b, lowest, f);
        t0 = now();
        if (fbf_body_step(b, 1) != FBF_OK) return -1.0;
        if (r > 0) best = fmin(best, now() - t0);
    }
    return best;
}

static int lowest_vertex(const fbf_mesh *m)
{
    int i, low = 0;
    for (i = 1; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] < m->positions[3 * low + 2]) low = i;
    return low;
}

/* `count` ticks (force only, or with the torque) and a sync every SYNC_EVERY; the ticks' times
 * sorted into ticks[], the syncs' median into *sync. Nonzero when a call failed. */
static int tick_run(fbf_haptic *h, double z, int count, int with_torque, double *ticks,
                    double *sync, haptic_row *row)
{
    static double syncs[TICKS / SYNC_EVERY];
    const double rot[4] = {0.0, 0.0, 0.0, 1.0};
    double f[3], t[3];
    fbf_haptic_info info;
    int i, s = 0;
    double active = 0.0;
    for (i = 0; i < count; i++) {
        const double p[3] = {0.0, 0.0, z + WOBBLE * sin(2.0 * 3.14159265358979 * i / 500.0)};
        double t0 = now();
        if (fbf_haptic_force(h, p, rot, f, with_torque ? t : NULL) != FBF_OK) return 1;
        ticks[i] = now() - t0;
        fbf_haptic_get_info(h, &info);
        row->exact &= info.exact;
        row->changes += info.changes;
        row->candidates = info.candidates;
        active += info.active;
        if ((i + 1) % SYNC_EVERY == 0) {
            t0 = now();
            if (fbf_haptic_sync(h) != FBF_OK) return 1;
            syncs[s++] = now() - t0;
        }
    }
    if (!with_torque) row->active = active / count;
    qsort(ticks, (size_t)count, sizeof *ticks, cmp_double);
    if (sync) *sync = median(syncs, s);
    return 0;
}

/* The force-only ticks (target h7) and then a quarter as many with the torque. */
static int run_ticks(haptic_row *row, fbf_body *b, int id, double z)
{
    static double ticks[TICKS];
    fbf_haptic *h = NULL;
    int failed;
    if (fbf_body_haptic_begin(b, id, &h) != FBF_OK) return 1;
    row->exact = 1;
    failed = tick_run(h, z, TICKS, 0, ticks, &row->sync, row);
    if (!failed) {
        row->tick = ticks[TICKS / 2];
        row->p99 = ticks[(TICKS * 99) / 100];
        row->worst = ticks[TICKS - 1];
        failed = tick_run(h, z, TICKS / 4, 1, ticks, NULL, row);
        row->torque_tick = ticks[TICKS / 8];
    }
    fbf_haptic_end(h);
    return failed;
}

static int haptic_case(haptic_row *row, int subdivisions)
{
    fbf_mesh m = {0};
    fbf_body *b;
    fbf_tool_def td = fbf_default_tool_def();
    fbf_tool_contact c;
    const double rot[4] = {0.0, 0.0, 0.0, 1.0};
    double z = -1.0;
    int id = -1, failed = 1;
    memset(row, 0, sizeof *row);
    row->tick = -1.0;
    if (!(b = haptic_body(subdivisions, &m))) goto done;
    snprintf(row->mesh, sizeof row->mesh, "icosphere-%d", m.vertex_count);
    row->N = m.vertex_count;
    if ((row->plain = plain_increment(b, lowest_vertex(&m))) < 0.0) goto done;
    fbf_body_reset(b);
    td.position[2] = z;
    if (fbf_body_add_tool(b, &td, &id) != FBF_OK) goto done;
    do { /* the press */
        const double p[3] = {0.0, 0.0, z += SQUEEZE};
        if (fbf_body_set_tool_pose(b, id, p, rot) != FBF_OK || fbf_body_step(b, 1) != FBF_OK)
            goto done;
        fbf_body_get_tool_contact(b, id, &c);
    } while (c.active_vertices < HAPTIC_LEVEL && z < -1.0 + MAX_TRAVEL);
    failed = run_ticks(row, b, id, z);
    row->ratio = row->tick / row->plain;
done:
    if (failed) snprintf(row->note, sizeof row->note, "failed: %s",
                         b ? fbf_body_last_error(b) : "no body");
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return failed;
}

int bench_haptic(haptic_table *t, const bench_options *o)
{
    static const int levels[] = {3, 5};
    int k, failed = 0;
    t->count = 0;
    for (k = 0; k < (o->quick ? 1 : 2); k++) failed |= haptic_case(&t->rows[t->count++], levels[k]);
    return failed;
}

void haptic_table_print(const haptic_table *t, FILE *out)
{
    int k;
    fprintf(out, "\nhaptic ticks (a plate pressing ~%d vertices, wobbling by %g; a sync every %d "
                 "ticks): microseconds, and the tick over a plain increment\n",
            HAPTIC_LEVEL, WOBBLE, SYNC_EVERY);
    fprintf(out, "%-16s %6s %7s %6s %9s %9s %9s %9s %10s %10s %9s %s\n", "mesh", "N", "active",
            "rows", "median", "p99", "max", "+torque", "sync ms", "plain ms", "tick/inc", "note");
    for (k = 0; k < t->count; k++) {
        const haptic_row *r = &t->rows[k];
        fprintf(out, "%-16s %6d %7.1f %6d %9.2f %9.2f %9.2f %9.2f %10.3f %10.3f %8.4fx %s%s\n",
                r->mesh, r->N, r->active, r->candidates, 1e6 * r->tick, 1e6 * r->p99,
                1e6 * r->worst, 1e6 * r->torque_tick, 1e3 * r->sync, 1e3 * r->plain, r->ratio,
                r->exact ? "" : "(not every tick exact) ", r->note);
    }
}

void haptic_table_json(const haptic_table *t, FILE *f)
{
    int k;
    fprintf(f, "  \"haptic\": [");
    for (k = 0; k < t->count; k++) {
        const haptic_row *r = &t->rows[k];
        fprintf(f, "%s\n    {\"mesh\": ", k ? "," : "");
        json_string(f, r->mesh);
        fprintf(f, ", \"N\": %d, \"active\": %.6g, \"rows\": %d, \"tick_s\": %.6g, "
                   "\"p99_s\": %.6g, \"max_s\": %.6g, \"torque_tick_s\": %.6g, \"sync_s\": %.6g, \"plain_s\": %.6g, "
                   "\"changes\": %ld, \"exact\": %d}",
                r->N, r->active, r->candidates, r->tick, r->p99, r->worst, r->torque_tick,
                r->sync, r->plain,
                r->changes, r->exact);
    }
    fprintf(f, "]");
}

int haptic_targets(const haptic_table *t, const bench_options *o, bench_target *out, int count)
{
    bench_target *g = &out[count];
    const haptic_row *small = t->count > 0 && t->rows[0].tick > 0.0 ? &t->rows[0] : NULL;
    const haptic_row *large = t->count > 1 && t->rows[1].tick > 0.0 ? &t->rows[1] : NULL;
    memset(g, 0, sizeof *g);
    snprintf(g->id, sizeof g->id, "h7");
    g->limit = TICK_LIMIT;
    if (!small || (!o->quick && !large)) {
        g->verdict = -1;
        snprintf(g->text, sizeof g->text, "a haptic tick with ~%d active contacts <= %.0f us at "
                 "N = 642 and 10242", HAPTIC_LEVEL, 1e6 * TICK_LIMIT);
        return count + 1;
    }
    g->value = large ? fmax(small->tick, large->tick) : small->tick;
    g->verdict = g->value <= TICK_LIMIT;
    if (large)
        snprintf(g->text, sizeof g->text, "haptic tick median %.2f us at N = %d (%.0f active), "
                 "%.2f us at N = %d (%.0f active): %.2fx across a %.0fx larger mesh; limit %.0f us",
                 1e6 * small->tick, small->N, small->active, 1e6 * large->tick, large->N,
                 large->active, large->tick / small->tick, (double)large->N / small->N,
                 1e6 * TICK_LIMIT);
    else
        snprintf(g->text, sizeof g->text, "haptic tick median %.2f us at N = %d (%.0f active; "
                 "--quick: N = 10242 not run); limit %.0f us", 1e6 * small->tick, small->N,
                 small->active, 1e6 * TICK_LIMIT);
    return count + 1;
}
