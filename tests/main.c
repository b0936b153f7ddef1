/* The test runner: `fbf-tests` runs every suite, `fbf-tests NAME` only the suite NAME.
 * Exits non-zero when any test fails; then prints how many tests skipped what this build lacks
 * (tests/skips.c). `fbf-tests --state-hashes` prints the state hashes of one run per solver (the
 * hardening suite compares two processes' lines); `fbf-tests --validation-table [--fine]` the
 * validation table of docs/validation.md (make validation). */
#include "fem_cases.h"
#include "helpers.h"
#include "suites.h"

#include <stdlib.h>
#include <string.h>

typedef Suite *(*suite_fn)(void);

int main(int argc, char **argv)
{
    static const suite_fn suites[] = {geometry_suite, lu_suite,         mesh_suite,  paper_suite,
                                      body_suite,     validation_suite, embed_suite, breast_suite,
                                      sparse_suite,   cholesky_suite,   solvers_suite,
                                      cull_suite,     concave_suite,    abi_suite,
                                      hardening_suite, steps_suite, tools_suite,
                                      interactive_suite, setters_suite, mesh_check_suite,
                                      mesh_quality_suite,
                                      readout_names_suite, snapshot_suite, units_suite,
                                      rows_suite,     grab_suite,
                                      corpus_suite,   elastic_suite,  fem_suite};
    const char *only = argc > 1 ? argv[1] : NULL;
    SRunner *runner = NULL;
    size_t i;
    int failed;

    if (only && strcmp(only, "--state-hashes") == 0) return test_print_state_hashes();
    if (only && strcmp(only, "--validation-table") == 0)
        return fem_print_table(argc > 2 && strcmp(argv[2], "--fine") == 0);
    test_skips_open();
    for (i = 0; i < sizeof suites / sizeof suites[0]; i++) {
        Suite *s = suites[i]();
        if (!runner) runner = srunner_create(s);
        else srunner_add_suite(runner, s);
    }
    srunner_run(runner, only, NULL, CK_NORMAL);
    failed = srunner_ntests_failed(runner);
    srunner_free(runner);
    test_skips_report();
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
