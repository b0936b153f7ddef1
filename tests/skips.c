/* Skipped tests (helpers.h): records in a temporary file shared by the runner and the tests. */
#include "helpers.h"

#include "solve.h"

#include <check.h>
#include <stdio.h>
#include <string.h>

enum { SKIP_LINE = 256, SKIP_MAX = 256 };

static FILE *skip_log;

int test_skips_open(void)
{
    skip_log = tmpfile();
    return skip_log != NULL;
}

/* Each record one line, "test\twhat": appended at the end of the shared file (the forked tests
 * share its offset with the runner, which writes nothing until it reads them back). */
void test_skip(const char *what)
{
    const char *name = tcase_name();
    if (!skip_log) return;
    fseek(skip_log, 0, SEEK_END);
    fprintf(skip_log, "%s\t%s\n", name ? name : "?", what);
    fflush(skip_log);
}

int test_solver_or_skip(fbf_solver id)
{
    char what[64];
    if (fbf_solver_available(id)) return 1;
    snprintf(what, sizeof what, "solver %s", fbf_solver_name(id));
    test_skip(what);
    return 0;
}

void test_skip_missing_solvers(void)
{
    int i;
    for (i = 0; i < fbf__solver_count(); i++) (void)test_solver_or_skip(fbf__solver_row_at(i)->id);
}

/* The records read back, each distinct line once (a loop records the same skip many times). */
static int read_records(char lines[][SKIP_LINE], int max)
{
    char line[SKIP_LINE];
    int n = 0, i;
    rewind(skip_log);
    while (fgets(line, sizeof line, skip_log)) {
        for (i = 0; i < n && strcmp(lines[i], line) != 0; i++) continue;
        if (i == n && n < max) strcpy(lines[n++], line);
    }
    return n;
}

/* Whether line names the test (the part before the tab) of length len that other names. */
static int same_test(const char *line, const char *other, size_t len)
{
    return strncmp(line, other, len) == 0 && line[len] == '\t';
}

/* The number of distinct tests among lines[0..n-1]. */
static int count_tests(char lines[][SKIP_LINE], int n)
{
    int i, j, tests = 0;
    for (i = 0; i < n; i++) {
        const size_t len = strcspn(lines[i], "\t");
        for (j = 0; j < i && !same_test(lines[j], lines[i], len); j++) continue;
        tests += j == i;
    }
    return tests;
}

/* "  test: what; what" for the test of lines[i], when it is that test's first line. */
static void print_test(char lines[][SKIP_LINE], int n, int i)
{
    const size_t len = strcspn(lines[i], "\t");
    const char *sep = ": ";
    int j;
    for (j = 0; j < i; j++)
        if (same_test(lines[j], lines[i], len)) return;
    printf("  %.*s", (int)len, lines[i]);
    for (j = i; j < n; j++)
        if (same_test(lines[j], lines[i], len)) {
            printf("%s%.*s", sep, (int)strcspn(lines[j] + len + 1, "\n"), lines[j] + len + 1);
            sep = "; ";
        }
    printf("\n");
}

int test_skips_report(void)
{
    static char lines[SKIP_MAX][SKIP_LINE];
    int n, tests, i;
    if (!skip_log) return 0;
    n = read_records(lines, SKIP_MAX);
    tests = count_tests(lines, n);
    printf("fbf-tests: %d test%s skipped in whole or in part%s\n", tests, tests == 1 ? "" : "s",
           tests ? ", for what this build lacks:" : "");
    for (i = 0; i < n; i++) print_test(lines, n, i);
    fclose(skip_log);
    skip_log = NULL;
    return tests;
}
