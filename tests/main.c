/* The test runner: `fbf-tests` runs every suite, `fbf-tests NAME` only the suite NAME.
 * Exits non-zero when any test fails; then prints how many tests skipped what this build lacks
 * (tests/skips.c). `fbf-tests --state-hashes` prints the state hashes of one run per solver (the
 * hardening suite compares two processes' lines); `fbf-tests --validation-table [--fine]` the
 * validation table of docs/validation.md (make validation). */
#define _POSIX_C_SOURCE 200809L /* fork, pipe */

#include "fem_cases.h"
#include "helpers.h"
#include "suites.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

typedef Suite *(*suite_fn)(void);

/* The failures of one runner over suites[k] (k < 0: every suite; only: the suite named). */
static int run_suites(const suite_fn *suites, size_t count, int k, const char *only)
{
    SRunner *runner = NULL;
    size_t i;
    int failed;
    for (i = 0; i < count; i++) {
        Suite *s;
        if (k >= 0 && (size_t)k != i) continue;
        s = suites[i]();
        if (!runner) runner = srunner_create(s);
        else srunner_add_suite(runner, s);
    }
    srunner_run(runner, only, NULL, CK_NORMAL);
    failed = srunner_ntests_failed(runner);
    srunner_free(runner);
    return failed;
}

/* FBF_TEST_JOBS (default 2): processes that run the suites side by side when every suite runs
 * (the machine's two cores: the sanitizer and coverage runs take half the time). */
static int jobs(void)
{
    const char *env = getenv("FBF_TEST_JOBS");
    const int n = env && *env ? atoi(env) : 2;
    return n < 1 ? 1 : n > 8 ? 8 : n;
}

/* The suites' indices go through a pipe; each worker takes the next (a read of one int from a
 * pipe is atomic) and runs it with its own runner and skip log, and exits with its failure
 * count. Returns the exit status. */
static int run_parallel(const suite_fn *suites, size_t count)
{
    int fd[2], k, failed = 0, workers = jobs();
    size_t i;
    if (pipe(fd) != 0) return EXIT_FAILURE;
    for (i = 0; i < count; i++) {
        const int index = (int)i;
        if (write(fd[1], &index, sizeof index) != (ssize_t)sizeof index) return EXIT_FAILURE;
    }
    close(fd[1]);
    fflush(stdout);
    for (k = 0; k < workers; k++) {
        const pid_t pid = fork();
        if (pid < 0) return EXIT_FAILURE;
        if (pid == 0) {
            int index, mine = 0;
            test_skips_open();
            while (read(fd[0], &index, sizeof index) == (ssize_t)sizeof index)
                mine += run_suites(suites, count, index, NULL);
            test_skips_report();
            fflush(stdout);
            _exit(mine > 100 ? 100 : mine);
        }
    }
    close(fd[0]);
    for (k = 0; k < workers; k++) {
        int status;
        if (wait(&status) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) failed = 1;
    }
    printf("fbf-tests: %d processes ran the suites: %s\n", workers,
           failed ? "FAILURES above" : "every test passed");
    return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}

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
                                      corpus_suite,   elastic_suite,  fem_suite,
                                      haptic_suite,   frames_suite,   select_suite,
                                      float_input_suite};
    const char *only = argc > 1 ? argv[1] : NULL;
    SRunner *runner = NULL;
    size_t i = 0;
    int failed;

    if (only && strcmp(only, "--state-hashes") == 0) return test_print_state_hashes();
    if (only && strcmp(only, "--validation-table") == 0)
        return fem_print_table(argc > 2 && strcmp(argv[2], "--fine") == 0);
    (void)i;
    (void)runner;
    if (!only && !getenv("CK_RUN_SUITE") && !getenv("CK_RUN_CASE") && jobs() > 1)
        return run_parallel(suites, sizeof suites / sizeof suites[0]);
    test_skips_open();
    failed = run_suites(suites, sizeof suites / sizeof suites[0], -1, only);
    test_skips_report();
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
