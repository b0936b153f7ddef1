/* `fiberfluid check FILE.obj` and `fiberfluid repair IN.obj OUT.obj` (fbf_mesh_check and
 * fbf_mesh_repair): every problem with its count, every triangle a repair drops by kind. A
 * regular file fbf_mesh_load_obj refuses is read again by the lenient reader (obj_lenient.c) and
 * checked or repaired as it stands; one neither can read, and any other file the loader refuses
 * (a FIFO, a device: they cannot be read twice), is an error (exit 1). */
#define _POSIX_C_SOURCE 200809L /* stat */

#include "cli.h"

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

typedef struct problem {
    size_t offset; /* of the int count in fbf_mesh_report */
    const char *key, *one, *many;
} problem;

#define AT(field) offsetof(fbf_mesh_report, field), #field
static const problem problems[] = {
    {AT(nonfinite_vertices), "vertex with a non-finite coordinate",
     "vertices with a non-finite coordinate"},
    {AT(bad_indices), "triangle naming a vertex out of range",
     "triangles naming a vertex out of range"},
    {AT(repeated_vertex_triangles), "triangle naming one vertex twice",
     "triangles naming one vertex twice"},
    {AT(degenerate_triangles), "degenerate (zero-area) triangle",
     "degenerate (zero-area) triangles"},
    {AT(duplicate_triangles), "duplicate triangle", "duplicate triangles"},
    {AT(unused_vertices), "unused vertex", "unused vertices"},
    {AT(coincident_vertices), "coincident vertex", "coincident vertices"},
    {AT(boundary_edges), "boundary edge (a hole)", "boundary edges (holes)"},
    {AT(nonmanifold_edges), "non-manifold edge", "non-manifold edges"},
    {AT(misoriented_edges), "misoriented edge", "misoriented edges"},
};
#define PROBLEMS ((int)(sizeof problems / sizeof *problems))

static int count_of(const fbf_mesh_report *r, int k)
{
    int v;
    memcpy(&v, (const char *)r + problems[k].offset, sizeof v);
    return v;
}

typedef struct mesh_args {
    const char *in, *out;
    double tolerance;
    int json;
} mesh_args;

static int usage(const char *cmd, const char *message)
{
    return cli_usage_error(cmd, message);
}

/* FILE [OUT] [--tolerance T] [--json]; files: how many file names are wanted. */
static int parse(const char *cmd, int argc, char **argv, int files, mesh_args *a)
{
    int i, got = 0;
    memset(a, 0, sizeof *a);
    for (i = 0; i < argc; i++) {
        const char *arg = argv[i];
        if (!strcmp(arg, "--help") || !strcmp(arg, "-h"))
            return cli_command_usage(cmd, stdout), -1;
        if (!strcmp(arg, "--json")) a->json = 1;
        else if (!strcmp(arg, "--tolerance") && i + 1 == argc)
            return usage(cmd, "--tolerance needs a value");
        else if (!strcmp(arg, "--tolerance")) {
            if (cli_number(argv[++i], &a->tolerance) || a->tolerance < 0)
                return usage(cmd, "--tolerance needs a number >= 0");
        } else if (!strncmp(arg, "--", 2)) {
            static const char *const names[] = {"json", "tolerance", "help"};
            const char *near = cli_nearest(arg + 2, strlen(arg + 2), names, 3);
            char message[CLI_MESSAGE];
            if (near)
                snprintf(message, sizeof message, "unknown option '%.200s'; did you mean --%s?",
                         arg, near);
            else snprintf(message, sizeof message, "unknown option '%.200s'", arg);
            return usage(cmd, message);
        } else if (got < files) {
            *(got++ ? &a->out : &a->in) = arg;
        } else {
            return usage(cmd, "too many file names");
        }
    }
    return got == files ? 0 : usage(cmd, files == 1 ? "needs FILE.obj" : "needs IN.obj OUT.obj");
}

/* 1 when path is a regular file: one that can be read a second time (not a FIFO, a socket or a
 * device such as /dev/zero, whose second reading would wait for a writer or never end). */
static int regular_file(const char *path)
{
    struct stat s;
    return stat(path, &s) == 0 && S_ISREG(s.st_mode);
}

/* The library's loader; when it refuses a regular file, the lenient reader (obj_lenient.c),
 * with what the loader said in *refusal (0 when the loader took the file). -1 when neither can
 * read it. */
static int load(const char *cmd, const char *path, fbf_mesh *m, cli_lenient_info *info,
                char *refusal, size_t size)
{
    char error[FBF_ERROR_SIZE], lenient_error[CLI_MESSAGE];
    fbf_status st = fbf_mesh_load_obj(path, NULL, m, error, sizeof error);
    memset(info, 0, sizeof *info);
    refusal[0] = '\0';
    if (st == FBF_OK) return 0;
    if (st != FBF_E_NOMEM && regular_file(path) &&
        cli_obj_lenient(path, m, info, lenient_error, sizeof lenient_error) == 0) {
        snprintf(refusal, size, "%s: %s", fbf_status_string(st), error);
        return 0;
    }
    fprintf(stderr, "fiberfluid %s: cannot load %s: %s: %s\n", cmd, path, fbf_status_string(st),
            error);
    return -1;
}

/* What only the lenient reader saw (faces it could not keep). */
static int print_lenient(FILE *out, const cli_lenient_info *info)
{
    int found = 0;
    if (info->short_faces)
        fprintf(out, "  %d face%s of fewer than 3 corners (left out)\n", info->short_faces,
                info->short_faces == 1 ? "" : "s"), found++;
    if (info->zero_indices)
        fprintf(out, "  %d face corner%s with index 0 (OBJ counts from 1)\n", info->zero_indices,
                info->zero_indices == 1 ? "" : "s"), found++;
    return found;
}

/* The counts as lines "  42 unused vertices"; returns how many problems. */
static int print_problems(FILE *out, const fbf_mesh_report *r)
{
    int k, found = 0;
    for (k = 0; k < PROBLEMS; k++) {
        const int c = count_of(r, k);
        if (c) fprintf(out, "  %d %s\n", c, c == 1 ? problems[k].one : problems[k].many), found++;
    }
    if (r->components > 1) fprintf(out, "  %d components (a body is one closed surface)\n",
                                    r->components), found++;
    if (r->volume <= 0) fprintf(out, "  enclosed volume %.6g <= 0: faces oriented inward\n",
                                r->volume), found++;
    return found;
}

/* The warnings of fbf_mesh_quality as lines "  10 sliver triangles ..."; returns how many. */
static int print_warnings(FILE *out, const fbf_mesh_quality_report *q)
{
    int found = 0;
    if (q->slivers)
        fprintf(out, "  %d sliver triangle%s (radius ratio 2r/R below %g); the worst: triangle %d, "
                "radius ratio %.3g, area %.3g (median %.3g)\n", q->slivers,
                q->slivers == 1 ? "" : "s", FBF_SLIVER_RADIUS_RATIO, q->worst_triangle,
                q->worst_radius_ratio, q->worst_triangle_area, q->median_area), found++;
    if (q->creases)
        fprintf(out, "  %d crease edge%s (normals more than %g degrees apart); the worst: edge "
                "%d-%d (triangles %d and %d), %.1f degrees\n", q->creases,
                q->creases == 1 ? "" : "s", FBF_CREASE_ANGLE, q->worst_edge[0], q->worst_edge[1],
                q->worst_edge_triangles[0], q->worst_edge_triangles[1], q->worst_edge_angle),
            found++;
    if (q->fold_backs)
        fprintf(out, "  %d fold-back%s (normals more than %g degrees apart: near-folded at rest; "
                "counted in the creases)\n", q->fold_backs, q->fold_backs == 1 ? "" : "s",
                FBF_FOLD_BACK_ANGLE), found++;
    return found;
}

/* The mesh's quality into *q; 0, or -1 (the message printed, *q without warnings). */
static int measure(const char *cmd, const fbf_mesh *m, fbf_mesh_quality_report *q)
{
    const fbf_status st = fbf_mesh_quality(m, q);
    if (st == FBF_OK) return 0;
    fprintf(stderr, "fiberfluid %s: no warnings: %s: %s\n", cmd, fbf_status_string(st),
            q->message);
    q->slivers = q->creases = q->fold_backs = 0;
    return -1;
}

static void json_pair(cli_json *j, const char *key, const int v[2])
{
    json_key(j, key);
    json_open(j, NULL, '[');
    json_int(j, v[0]), json_int(j, v[1]);
    json_close(j, ']');
}

static void json_warnings(cli_json *j, const fbf_mesh_quality_report *q)
{
    json_key(j, "warnings");
    json_open(j, NULL, '{');
    json_key(j, "measured_triangles"), json_int(j, q->measured_triangles);
    json_key(j, "slivers"), json_int(j, q->slivers);
    json_key(j, "worst_triangle"), json_int(j, q->worst_triangle);
    json_key(j, "worst_radius_ratio"), json_number(j, q->worst_radius_ratio);
    json_key(j, "worst_triangle_area"), json_number(j, q->worst_triangle_area);
    json_key(j, "median_area"), json_number(j, q->median_area);
    json_key(j, "measured_edges"), json_int(j, q->measured_edges);
    json_key(j, "creases"), json_int(j, q->creases);
    json_key(j, "fold_backs"), json_int(j, q->fold_backs);
    json_pair(j, "worst_edge", q->worst_edge);
    json_pair(j, "worst_edge_triangles", q->worst_edge_triangles);
    json_key(j, "worst_edge_angle"), json_number(j, q->worst_edge_angle);
    json_key(j, "message"), json_string(j, q->message);
    json_close(j, '}');
}

static void print_summary(FILE *out, const char *path, const fbf_mesh_report *r)
{
    fprintf(out, "%s: %d vertices, %d triangles, %d component%s, volume %.6g\n", path,
            r->vertex_count, r->triangle_count, r->components, r->components == 1 ? "" : "s",
            r->volume);
}

static void print_json(const char *path, fbf_status st, const fbf_mesh_report *r,
                       const fbf_mesh_quality_report *q, const cli_lenient_info *info,
                       const char *refusal)
{
    cli_json j;
    int k;
    json_open(&j, stdout, '{');
    json_key(&j, "file"), json_string(&j, path);
    json_key(&j, "valid"), json_int(&j, st == FBF_OK && !refusal[0]);
    json_key(&j, "loader"), json_string(&j, refusal[0] ? refusal : "ok");
    json_key(&j, "short_faces"), json_int(&j, info->short_faces);
    json_key(&j, "zero_indices"), json_int(&j, info->zero_indices);
    json_key(&j, "vertices"), json_int(&j, r->vertex_count);
    json_key(&j, "triangles"), json_int(&j, r->triangle_count);
    for (k = 0; k < PROBLEMS; k++) {
        json_key(&j, problems[k].key), json_int(&j, count_of(r, k));
    }
    json_key(&j, "components"), json_int(&j, r->components);
    json_key(&j, "volume"), json_number(&j, r->volume);
    json_key(&j, "message"), json_string(&j, r->message);
    json_warnings(&j, q);
    json_close(&j, '}');
}

/* "warnings ...:" and the warnings, when there are any. */
static void report_warnings(FILE *out, const fbf_mesh_quality_report *q, const char *heading)
{
    if (q->slivers || q->creases) {
        fprintf(out, "%s\n", heading);
        print_warnings(out, q);
    }
}

#define CHECK_WARNINGS                                                                            \
    "warnings (0-based indices; not problems: a body accepts them, a step may find them hard):"

/* The report of a check; 0 valid, 1 problems (listed), as the exit code. The warnings do not
 * change it. */
static int report(const char *path, fbf_status st, const fbf_mesh_report *r,
                  const fbf_mesh_quality_report *q, int json, const cli_lenient_info *info,
                  const char *refusal)
{
    FILE *out = json ? stderr : stdout;
    int found;
    if (json) print_json(path, st, r, q, info, refusal);
    print_summary(out, path, r);
    if (refusal[0])
        fprintf(out, "the OBJ loader refuses the file (%s); read leniently:\n", refusal);
    if (st == FBF_OK && !refusal[0]) {
        fprintf(out, "valid: no problems\n");
        report_warnings(out, q, CHECK_WARNINGS);
        return CLI_OK;
    }
    fprintf(out, "problems:\n");
    found = print_problems(out, r) + print_lenient(out, info);
    if (!found) fprintf(out, "  %s\n", r->message[0] ? r->message : refusal);
    else if (found > 1 && r->message[0]) fprintf(out, "first: %s\n", r->message);
    report_warnings(out, q, CHECK_WARNINGS);
    return CLI_REFUSED;
}

int cli_check(int argc, char **argv)
{
    mesh_args a;
    fbf_mesh m;
    fbf_mesh_report r;
    fbf_mesh_quality_report q;
    fbf_status st;
    cli_lenient_info info;
    char refusal[FBF_ERROR_SIZE + 64];
    int rc = parse("check", argc, argv, 1, &a);
    if (rc) return rc < 0 ? CLI_OK : rc;
    if (load("check", a.in, &m, &info, refusal, sizeof refusal)) return CLI_REFUSED;
    st = fbf_mesh_check(&m, a.tolerance, &r);
    (void)measure("check", &m, &q);
    fbf_mesh_free(&m);
    if (st != FBF_OK && st != FBF_E_BAD_MESH) {
        fprintf(stderr, "fiberfluid check: %s: %s\n", fbf_status_string(st), r.message);
        return CLI_REFUSED;
    }
    return report(a.in, st, &r, &q, a.json, &info, refusal);
}

/* The input's triangles a repair drops, by kind (each counted once, in this order). */
typedef struct drops {
    int out_of_range, repeated, duplicate;
} drops;

static int compare_triples(const void *a, const void *b)
{
    const int *x = a, *y = b;
    int k;
    for (k = 0; k < 3; k++)
        if (x[k] != y[k]) return x[k] < y[k] ? -1 : 1;
    return 0;
}

static void sort3(const int *t, int *out)
{
    int a = t[0], b = t[1], c = t[2], x;
    if (a > b) x = a, a = b, b = x;
    if (b > c) x = b, b = c, c = x;
    if (a > b) x = a, a = b, b = x;
    out[0] = a, out[1] = b, out[2] = c;
}

/* Counts them on the input (before merging coincident vertices); -1 out of memory. */
static int count_drops(const fbf_mesh *m, drops *d)
{
    int *keys = malloc(sizeof *keys * 3 * (size_t)(m->triangle_count + 1));
    int i, k, kept = 0;
    memset(d, 0, sizeof *d);
    if (!keys) return -1;
    for (i = 0; i < m->triangle_count; i++) {
        const int *t = m->triangles + 3 * i;
        int bad = 0;
        for (k = 0; k < 3; k++) bad |= t[k] < 0 || t[k] >= m->vertex_count;
        if (bad) d->out_of_range++;
        else if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) d->repeated++;
        else sort3(t, keys + 3 * kept++);
    }
    qsort(keys, (size_t)kept, 3 * sizeof *keys, compare_triples);
    for (i = 1; i < kept; i++) d->duplicate += !compare_triples(keys + 3 * (i - 1), keys + 3 * i);
    free(keys);
    return 0;
}

/* "; 1 unused vertex dropped" / "; 2 unused vertices dropped" */
static void change(int count, const char *one, const char *many, const char *done)
{
    if (count) printf("; %d %s %s", count, count == 1 ? one : many, done);
}

/* What the repair changed: the triangles dropped by kind, the vertices dropped or merged. */
static void print_changes(const fbf_mesh_report *before, const fbf_mesh_report *after,
                          const drops *d)
{
    const int dropped = before->triangle_count - after->triangle_count;
    const int merged = dropped - d->out_of_range - d->repeated - d->duplicate;
    printf("repaired: %d -> %d vertices, %d -> %d triangles", before->vertex_count,
           after->vertex_count, before->triangle_count, after->triangle_count);
    change(d->out_of_range, "triangle naming a vertex out of range",
           "triangles naming a vertex out of range", "dropped");
    change(d->repeated, "triangle naming one vertex twice", "triangles naming one vertex twice",
           "dropped");
    change(d->duplicate, "duplicate triangle", "duplicate triangles", "dropped");
    change(merged > 0 ? merged : 0, "triangle collapsed by merging coincident vertices",
           "triangles collapsed by merging coincident vertices", "dropped");
    change(before->unused_vertices, "unused vertex", "unused vertices", "dropped");
    change(before->coincident_vertices, "coincident vertex", "coincident vertices", "merged");
    if (before->misoriented_edges && !after->misoriented_edges) printf("; faces reoriented");
    if (before->volume < 0 && after->volume > 0) printf("; turned outward");
    if (!dropped && before->vertex_count == after->vertex_count &&
        !before->misoriented_edges && !(before->volume < 0))
        printf("; nothing to change");
    printf("\n");
}

int cli_repair(int argc, char **argv)
{
    mesh_args a;
    fbf_mesh m, out;
    fbf_mesh_report before, after;
    fbf_mesh_quality_report q;
    fbf_status st;
    cli_lenient_info info;
    char refusal[FBF_ERROR_SIZE + 64];
    drops d;
    int rc = parse("repair", argc, argv, 2, &a);
    if (rc) return rc < 0 ? CLI_OK : rc;
    if (load("repair", a.in, &m, &info, refusal, sizeof refusal)) return CLI_REFUSED;
    if (refusal[0]) {
        printf("the OBJ loader refuses %s (%s); repairing its lenient reading\n", a.in, refusal);
        if (info.short_faces)
            printf("  %d face%s of fewer than 3 corners left out\n", info.short_faces,
                   info.short_faces == 1 ? "" : "s");
    }
    (void)fbf_mesh_check(&m, a.tolerance, &before);
    if (count_drops(&m, &d)) {
        fprintf(stderr, "fiberfluid repair: out of memory\n");
        fbf_mesh_free(&m);
        return CLI_REFUSED;
    }
    st = fbf_mesh_repair(&m, a.tolerance, NULL, &out, &after);
    fbf_mesh_free(&m);
    if (st != FBF_OK && st != FBF_E_BAD_MESH) {
        fprintf(stderr, "fiberfluid repair: %s: %s\n", fbf_status_string(st), after.message);
        return CLI_REFUSED;
    }
    if (fbf_mesh_save_obj(a.out, &out) != FBF_OK) {
        fprintf(stderr, "fiberfluid repair: cannot write %s\n", a.out);
        fbf_mesh_free(&out);
        return CLI_REFUSED;
    }
    (void)measure("repair", &out, &q);
    fbf_mesh_free(&out);
    print_changes(&before, &after, &d);
    printf("wrote %s\n", a.out);
    report_warnings(stdout, &q, "left as they are (warnings, not problems: a repair does not "
                                "change them):");
    if (st == FBF_OK) return CLI_OK;
    printf("could not repair:\n");
    if (!print_problems(stdout, &after)) printf("  %s\n", after.message);
    return CLI_REFUSED;
}
