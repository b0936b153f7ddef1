/* `fiberfluid check FILE.obj` and `fiberfluid repair IN.obj OUT.obj` (fbf_mesh_check and
 * fbf_mesh_repair): every problem with its count. */
#include "cli.h"

#include <stdio.h>
#include <string.h>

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
    fprintf(stderr, "fiberfluid %s: %s\n\n", cmd, message);
    cli_usage(stderr);
    return CLI_USAGE;
}

/* FILE [OUT] [--tolerance T] [--json]; files: how many file names are wanted. */
static int parse(const char *cmd, int argc, char **argv, int files, mesh_args *a)
{
    int i, got = 0;
    memset(a, 0, sizeof *a);
    for (i = 0; i < argc; i++) {
        const char *arg = argv[i];
        if (!strcmp(arg, "--help") || !strcmp(arg, "-h")) return cli_usage(stdout), -1;
        if (!strcmp(arg, "--json")) a->json = 1;
        else if (!strcmp(arg, "--tolerance") && i + 1 < argc) {
            if (cli_number(argv[++i], &a->tolerance) || a->tolerance < 0)
                return usage(cmd, "--tolerance needs a number >= 0");
        } else if (!strncmp(arg, "--", 2)) {
            char message[CLI_MESSAGE];
            snprintf(message, sizeof message, "unknown option '%s'", arg);
            return usage(cmd, message);
        } else if (got < files) {
            *(got++ ? &a->out : &a->in) = arg;
        } else {
            return usage(cmd, "too many file names");
        }
    }
    return got == files ? 0 : usage(cmd, files == 1 ? "needs FILE.obj" : "needs IN.obj OUT.obj");
}

static int load(const char *cmd, const char *path, fbf_mesh *m)
{
    char error[FBF_ERROR_SIZE];
    fbf_status st = fbf_mesh_load_obj(path, NULL, m, error, sizeof error);
    if (st == FBF_OK) return 0;
    fprintf(stderr, "fiberfluid %s: cannot load %s: %s: %s\n", cmd, path, fbf_status_string(st),
            error);
    return -1;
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

static void print_summary(FILE *out, const char *path, const fbf_mesh_report *r)
{
    fprintf(out, "%s: %d vertices, %d triangles, %d component%s, volume %.6g\n", path,
            r->vertex_count, r->triangle_count, r->components, r->components == 1 ? "" : "s",
            r->volume);
}

static void print_json(const char *path, fbf_status st, const fbf_mesh_report *r)
{
    cli_json j;
    int k;
    json_open(&j, stdout, '{');
    json_key(&j, "file"), json_string(&j, path);
    json_key(&j, "valid"), json_int(&j, st == FBF_OK);
    json_key(&j, "vertices"), json_int(&j, r->vertex_count);
    json_key(&j, "triangles"), json_int(&j, r->triangle_count);
    for (k = 0; k < PROBLEMS; k++) {
        json_key(&j, problems[k].key), json_int(&j, count_of(r, k));
    }
    json_key(&j, "components"), json_int(&j, r->components);
    json_key(&j, "volume"), json_number(&j, r->volume);
    json_key(&j, "message"), json_string(&j, r->message);
    json_close(&j, '}');
}

/* The report of a check; 0 valid, 1 problems (listed), as the exit code. */
static int report(const char *path, fbf_status st, const fbf_mesh_report *r, int json)
{
    FILE *out = json ? stderr : stdout;
    int found;
    if (json) print_json(path, st, r);
    print_summary(out, path, r);
    if (st == FBF_OK) {
        fprintf(out, "valid: no problems\n");
        return CLI_OK;
    }
    fprintf(out, "problems:\n");
    found = print_problems(out, r);
    if (!found) fprintf(out, "  %s\n", r->message);           /* what only the body refuses */
    else if (found > 1 && r->message[0]) fprintf(out, "first: %s\n", r->message);
    return CLI_REFUSED;
}

int cli_check(int argc, char **argv)
{
    mesh_args a;
    fbf_mesh m;
    fbf_mesh_report r;
    fbf_status st;
    int rc = parse("check", argc, argv, 1, &a);
    if (rc) return rc < 0 ? CLI_OK : rc;
    if (load("check", a.in, &m)) return CLI_REFUSED;
    st = fbf_mesh_check(&m, a.tolerance, &r);
    fbf_mesh_free(&m);
    if (st != FBF_OK && st != FBF_E_BAD_MESH) {
        fprintf(stderr, "fiberfluid check: %s: %s\n", fbf_status_string(st), r.message);
        return CLI_REFUSED;
    }
    return report(a.in, st, &r, a.json);
}

/* What the repair changed: the differences of the counts. */
static void print_changes(const fbf_mesh_report *before, const fbf_mesh_report *after)
{
    printf("repaired: %d -> %d vertices, %d -> %d triangles", before->vertex_count,
           after->vertex_count, before->triangle_count, after->triangle_count);
    if (before->unused_vertices) printf("; %d unused vertices dropped", before->unused_vertices);
    if (before->coincident_vertices)
        printf("; %d coincident vertices merged", before->coincident_vertices);
    if (before->misoriented_edges && !after->misoriented_edges) printf("; faces reoriented");
    if (before->volume < 0 && after->volume > 0) printf("; turned outward");
    printf("\n");
}

int cli_repair(int argc, char **argv)
{
    mesh_args a;
    fbf_mesh m, out;
    fbf_mesh_report before, after;
    fbf_status st;
    int rc = parse("repair", argc, argv, 2, &a);
    if (rc) return rc < 0 ? CLI_OK : rc;
    if (load("repair", a.in, &m)) return CLI_REFUSED;
    (void)fbf_mesh_check(&m, a.tolerance, &before);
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
    fbf_mesh_free(&out);
    print_changes(&before, &after);
    printf("wrote %s\n", a.out);
    if (st == FBF_OK) return CLI_OK;
    printf("could not repair:\n");
    if (!print_problems(stdout, &after)) printf("  %s\n", after.message);
    return CLI_REFUSED;
}
