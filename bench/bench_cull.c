/* The culling table of fbf-bench (issue: concave objects): fiber culling through the BVH against
 * the brute-force oracle (every triangle per fiber) on generated tori and the real meshes, with
 * the kept fraction. Targets: liver-smooth.obj culled in under 10 s, and >= 20x brute force. */
#include "bench.h"
#include "cull.h"
#include "fiberfluid.h"

#include <stdlib.h>
#include <string.h>

typedef struct cull_case {
    const char *name;  /* torus RxS or a file of the mesh folder */
    int segments, rings; /* torus resolution (0 for a file) */
    int brute;         /* also run the brute-force oracle */
    int quick;         /* part of --quick */
} cull_case;

static int load(const cull_case *c, const bench_options *o, fbf_mesh *m)
{
    char path[1024];
    if (c->segments) return fbf_mesh_torus(1.0, 0.3, c->segments, c->rings, NULL, m) != FBF_OK;
    snprintf(path, sizeof path, "%s/%s", o->meshes, c->name);
    return fbf_mesh_load_obj(path, NULL, m, NULL, 0) != FBF_OK;
}

/* Seconds of one culling run into kept (median of `runs`), or a negative value on failure. */
static double time_cull(const fbf_mesh *m, int brute, int runs, unsigned char *kept, long *count)
{
    double t[16];
    int r;
    for (r = 0; r < runs && r < 16; r++) {
        double t0 = now();
        if (fbf__cull_fibers(m->vertex_count, m->positions, m->triangle_count, m->triangles, NULL,
                             brute, kept, count) != FBF_OK)
            return -1.0;
        t[r] = now() - t0;
    }
    for (r = 1; r < runs && r < 16; r++) { /* insertion sort: runs is small */
        double v = t[r];
        int k = r - 1;
        while (k >= 0 && t[k] > v) t[k + 1] = t[k], k--;
        t[k + 1] = v;
    }
    return t[(runs < 16 ? runs : 16) / 2];
}

static void cull_row(cull_table *tab, const cull_case *c, const bench_options *o)
{
    cull_row_t *row = &tab->rows[tab->count++];
    size_t bytes;
    unsigned char *bvh = NULL, *brute = NULL;
    fbf_mesh m;
    memset(row, 0, sizeof *row);
    snprintf(row->mesh, sizeof row->mesh, "%s", c->name);
    row->bvh = row->brute = -1.0;
    if (load(c, o, &m)) {
        snprintf(row->note, sizeof row->note, "cannot load");
        return;
    }
    row->N = m.vertex_count;
    row->triangles = m.triangle_count;
    bytes = fbf__cull_bitset_bytes(m.vertex_count);
    bvh = calloc(bytes, 1);
    brute = calloc(bytes, 1);
    if (bvh && brute) {
        long kept = 0, kept_brute = 0;
        row->bvh = time_cull(&m, 0, o->repeats, bvh, &kept);
        row->kept_fraction = (double)kept / (0.5 * m.vertex_count * (m.vertex_count - 1.0));
        if (c->brute) {
            row->brute = time_cull(&m, 1, 1, brute, &kept_brute);
            row->same = kept == kept_brute && memcmp(bvh, brute, bytes) == 0;
        } else {
            snprintf(row->note, sizeof row->note, "brute force skipped (minutes)");
        }
    }
    free(bvh);
    free(brute);
    fbf_mesh_free(&m);
}

int bench_cull(cull_table *t, const bench_options *o)
{
    static const cull_case cases[] = {
        {"torus 12x6", 12, 6, 1, 1},      {"torus 24x12", 24, 12, 1, 0},
        {"torus 48x24", 48, 24, 1, 0},    {"liver2.obj", 0, 0, 1, 0},
        {"liver-smooth.obj", 0, 0, 1, 0}, {"malleus.obj", 0, 0, 1, 0},
        {"spot.obj", 0, 0, 0, 0},         {"ball.obj", 0, 0, 1, 1}};
    size_t k;
    int failed = 0;
    t->count = 0;
    for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        if (o->quick && !cases[k].quick) continue;
        cull_row(t, &cases[k], o);
        failed |= t->rows[t->count - 1].bvh < 0.0;
    }
    return failed;
}

void cull_table_print(const cull_table *t, FILE *out)
{
    int k;
    fprintf(out, "\nculling (fibers leaving the object, docs/method.md): BVH vs brute force\n");
    fprintf(out, "%-18s %6s %7s %8s %10s %10s %8s %5s\n", "mesh", "N", "N'", "kept", "BVH [s]",
            "brute [s]", "speed-up", "same");
    for (k = 0; k < t->count; k++) {
        const cull_row_t *r = &t->rows[k];
        fprintf(out, "%-18s %6d %7d %7.1f%% %10.4f ", r->mesh, r->N, r->triangles,
                100.0 * r->kept_fraction, r->bvh);
        if (r->brute >= 0.0)
            fprintf(out, "%10.3f %7.1fx %5s\n", r->brute, r->brute / r->bvh, r->same ? "yes" : "NO");
        else
            fprintf(out, "%10s %8s %5s  %s\n", "-", "-", "-", r->note);
    }
}

void cull_table_json(const cull_table *t, FILE *f)
{
    int k;
    fprintf(f, "  \"culling\": [");
    for (k = 0; k < t->count; k++) {
        const cull_row_t *r = &t->rows[k];
        fprintf(f, "%s\n    {\"mesh\": \"%s\", \"N\": %d, \"triangles\": %d, \"kept_fraction\": %.6f, "
                   "\"bvh_s\": %.6g, \"brute_s\": %.6g, \"same\": %s}",
                k ? "," : "", r->mesh, r->N, r->triangles, r->kept_fraction, r->bvh, r->brute,
                r->brute >= 0.0 ? (r->same ? "true" : "false") : "null");
    }
    fprintf(f, "]");
}

int cull_targets(const cull_table *t, struct bench_target *out, int count)
{
    int k;
    for (k = 0; k < t->count; k++) {
        const cull_row_t *r = &t->rows[k];
        bench_target *a = &out[count], *b = &out[count + 1];
        if (strcmp(r->mesh, "liver-smooth.obj") != 0 || r->bvh < 0.0) continue;
        memset(a, 0, 2 * sizeof *a);
        snprintf(a->id, sizeof a->id, "e1");
        a->value = r->bvh;
        a->limit = 10.0;
        a->verdict = r->bvh < 10.0;
        snprintf(a->text, sizeof a->text, "culling liver-smooth.obj (%d vertices) with the BVH: "
                 "%.3f s (target < 10 s), kept %.1f %% of the fibers", r->N, r->bvh,
                 100.0 * r->kept_fraction);
        snprintf(b->id, sizeof b->id, "e2");
        b->limit = 20.0;
        b->value = r->brute > 0.0 ? r->brute / r->bvh : 0.0;
        b->verdict = r->brute > 0.0 ? b->value >= 20.0 && r->same : -1;
        snprintf(b->text, sizeof b->text, "BVH vs brute force on liver-smooth.obj: %.3f s vs "
                 "%.3f s = %.1fx (target >= 20x), same fiber set: %s", r->bvh, r->brute,
                 b->value, r->same ? "yes" : "no");
        return count + 2;
    }
    return count;
}
