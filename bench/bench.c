/*
 * fbf-bench: fiberfluid's solvers against OpenBLAS/LAPACKE on this machine (`make bench`).
 *
 *   fbf-bench [--quick] [--repeats N] [--json FILE] [--section NAME]
 *
 * The kernel sections (bench_kernels.c: "lu", "cholesky") fill the kernel table: a fiberfluid
 * time, the same operation in OpenBLAS with one thread (the reference of the ratio) and with its
 * default thread count, and how far the two answers are apart. The "solvers" section
 * (bench_solvers.c) runs the library's solvers on icospheres and real meshes against OpenBLAS on
 * the identical dense system and prints its own table, the culling table (bench_cull.c) follows,
 * then the step table (bench_steps.c: the cost of an increment by volume and stepping scheme),
 * the contact table (bench_contact.c: increments of two plates pressing a sphere), the
 * interactive table (bench_interactive.c: drag frames, new fixes and nonlinear increments against
 * the paths they replace), then the targets (bench_targets.c), PASS or FAIL. --json writes them
 * all; --section runs one section (the others' tables stay empty, their targets "not measured").
 * This file is the driver: the options, the order of the sections and the JSON file.
 */
#include "bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Everything the run measured: the kernel table ("rows"), the solver table ("solvers"), the
 * culling table, the step table, the contact table, the interactive table and the targets. */
typedef struct bench_results {
    bench_table kernels;
    solver_table solvers;
    cull_table culling;
    elastic_table elastic;
    haptic_table haptic;
    step_table steps;
    contact_table contact;
    interactive_table interactive;
    bench_target targets[MAX_TARGETS];
    int target_count;
} bench_results;

static int results_write_json(const bench_results *res, const machine_info *m,
                              const bench_options *o, const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fprintf(f, "{\n  \"fiberfluid\": \"%s\",\n", FBF_VERSION_STRING);
    machine_json(m, o, f);
    fprintf(f, ",\n  \"repeats\": %d,\n", o->repeats);
    table_json(&res->kernels, f);
    fprintf(f, ",\n");
    solver_table_json(&res->solvers, f);
    fprintf(f, ",\n");
    cull_table_json(&res->culling, f);
    fprintf(f, ",\n");
    elastic_table_json(&res->elastic, f);
    fprintf(f, ",\n");
    haptic_table_json(&res->haptic, f);
    fprintf(f, ",\n");
    step_table_json(&res->steps, f);
    fprintf(f, ",\n");
    contact_table_json(&res->contact, f);
    fprintf(f, ",\n");
    interactive_table_json(&res->interactive, f);
    fprintf(f, ",\n");
    targets_json(res->targets, res->target_count, f);
    fprintf(f, "\n}\n");
    return fclose(f) == 0 ? 0 : -1;
}

/* ---------------------------------------------------------------------------------------------
 * Options and main.
 */
/* The sections --section names, in the order they run. */
static const char *const SECTIONS[] = {"solvers", "steps", "contact", "interactive", "kernels",
                                       "culling", "elastic", "haptic"};

static int section_on(const bench_options *o, const char *name)
{
    return !o->section || strcmp(o->section, name) == 0;
}

static int section_known(const char *name)
{
    size_t k;
    for (k = 0; k < sizeof SECTIONS / sizeof SECTIONS[0]; k++)
        if (strcmp(SECTIONS[k], name) == 0) return 1;
    return 0;
}

static void usage(FILE *out)
{
    fprintf(out, "usage: fbf-bench [--quick] [--repeats N] [--json FILE] [--section NAME]\n"
                 "  --quick      only the small sizes: n = 487 and 642 kernels, icosphere-162 and\n"
                 "               ball.obj solvers, icosphere-642 steps, icosphere-642 contact at\n"
                 "               100 active vertices, liver2 and icosphere-642 interactive (CI)\n"
                 "  --repeats N  timed runs per measurement, median reported (default 5; the\n"
                 "               solvers use at most 3 above N = 1200 and 1 above N = 3000)\n"
                 "  --json FILE  also write the tables and targets as JSON\n"
                 "  --section NAME  only one section: solvers, steps, contact, interactive,\n"
                 "               kernels, culling, elastic or haptic\n"
                 "environment: FBF_MESHES, the folder of the real meshes (default "
                 "../shared/meshes);\n"
                 "  FBF_BENCH_CONTACT_SECONDS, the contact section's budget per mesh (default "
                 "8 and 22)\n");
}

static int parse_options(int argc, char **argv, bench_options *o, const char **json)
{
    const char *meshes = getenv("FBF_MESHES");
    int i;
    o->quick = 0;
    o->repeats = 5;
    o->meshes = meshes && meshes[0] ? meshes : "../shared/meshes";
    o->section = NULL;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0) {
            o->quick = 1;
        } else if (strcmp(argv[i], "--json") == 0 && i + 1 < argc) {
            *json = argv[++i];
        } else if (strcmp(argv[i], "--repeats") == 0 && i + 1 < argc && atoi(argv[i + 1]) > 0) {
            o->repeats = atoi(argv[++i]);
        } else if (strcmp(argv[i], "--section") == 0 && i + 1 < argc &&
                   section_known(argv[i + 1])) {
            o->section = argv[++i];
        } else {
            usage(strcmp(argv[i], "--help") == 0 ? stdout : stderr);
            return strcmp(argv[i], "--help") == 0 ? 0 : 2;
        }
    }
    return -1;
}

int main(int argc, char **argv)
{
    static bench_results res;
    bench_options o;
    machine_info m;
    const char *json = NULL;
    int rc = parse_options(argc, argv, &o, &json);

    if (rc >= 0) return rc;
    rc = 0;
    o.blas_threads = openblas_get_num_threads();
    machine_read(&m);
    machine_print(&m, &o, stdout);

    /* The solvers first: their children then inherit a parent that has not run OpenBLAS yet. */
    if (section_on(&o, "solvers")) rc |= bench_solvers(&res.solvers, &o);
    /* in this process, before OpenBLAS has threads here */
    if (section_on(&o, "steps")) rc |= bench_steps(&res.steps, &o);
    if (section_on(&o, "contact")) rc |= bench_contact(&res.contact, &o);
    if (section_on(&o, "interactive")) rc |= bench_interactive(&res.interactive, &o);
    if (section_on(&o, "kernels")) rc |= bench_kernels(&res.kernels, &o);
    if (section_on(&o, "culling")) rc |= bench_cull(&res.culling, &o);
    if (section_on(&o, "elastic")) rc |= bench_elastic(&res.elastic, &o);
    if (section_on(&o, "haptic")) rc |= bench_haptic(&res.haptic, &o);
    if (section_on(&o, "kernels")) table_print(&res.kernels, &o, stdout);
    if (section_on(&o, "solvers")) solver_table_print(&res.solvers, stdout);
    if (section_on(&o, "culling")) cull_table_print(&res.culling, stdout);
    if (section_on(&o, "elastic")) elastic_table_print(&res.elastic, stdout);
    if (section_on(&o, "haptic")) haptic_table_print(&res.haptic, stdout);
    if (section_on(&o, "steps")) step_table_print(&res.steps, stdout);
    if (section_on(&o, "contact")) contact_table_print(&res.contact, stdout);
    if (section_on(&o, "interactive")) interactive_table_print(&res.interactive, stdout);
    res.target_count = targets_evaluate(&res.kernels, &res.solvers, &o, res.targets);
    res.target_count = cull_targets(&res.culling, res.targets, res.target_count);
    res.target_count = step_targets(&res.steps, &o, res.targets, res.target_count);
    res.target_count = contact_targets(&res.contact, &o, res.targets, res.target_count);
    res.target_count = interactive_targets(&res.interactive, &o, res.targets, res.target_count);
    res.target_count = haptic_targets(&res.haptic, &o, res.targets, res.target_count);
    targets_print(res.targets, res.target_count, stdout);
    if (json && results_write_json(&res, &m, &o, json) != 0) {
        fprintf(stderr, "fbf-bench: cannot write %s\n", json);
        rc = 1;
    }
    return rc ? 1 : 0;
}
