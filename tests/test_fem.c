/* Issue 21, validation against FEM references (docs/validation.md): every row of the table at
 * the coarse meshes (642-vertex spheres, 572-vertex domes; skipped, and reported, under the
 * sanitizers) with its tolerance, both models. The elastic
 * model's tolerances are what it reaches at these meshes, with margin; the fine meshes' (2562,
 * the acceptance's 5 %) are `make validation`'s, recorded in docs/validation.md. The fibers'
 * rows pin the calibration facts: with Y = E their answers are off by the factors the table
 * states (Y is not E), and a test fails if they change. */
#include "helpers.h"
#include "suites.h"

#include "fem_cases.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The elastic model at 642 / 572 vertices: |error| within tolerance (relative; exponents
 * absolute), measured (docs/validation.md) with a margin. The hung bodies' errors are the
 * support's discretisation (the last fixed ring of vertices against the FEM's exact cap edge,
 * where the traction is singular), the plates' at small delta the contact's (one ring of
 * vertices touches). */
static const double elastic_tolerance[FEM_CASE_COUNT] = {
    /* sphere, prolate, oblate hung (+12.6, +10.0, +17.4 %) */ 0.15, 0.13, 0.20,
    /* domes under gravity (+3.4, +6.3 %) */ 0.05, 0.08,
    /* dome paddle (+1.5 %) */ 0.04,
    /* plates 0.02, 0.1, 0.2 (-41.6, -8.5, -1.9 %) */ 0.45, 0.11, 0.04,
    /* exponents (+0.009, +0.042) */ 0.05, 0.08};

/* The fibers with Y = E: the factor Y/E that matches the FEM (sags: u_fibers / u_FEM; forces:
 * F_FEM / F_fibers), measured 2.10, 1.44, 3.17, 2.19, 3.60, 1.41, 9.19, 3.00, 2.20, within
 * [lo, hi]; for the exponents (1.94, 1.75), the exponent itself. */
static const double fiber_factor[FEM_CASE_COUNT][2] = {
    {1.8, 2.4}, {1.2, 1.7}, {2.7, 3.7}, {1.9, 2.5}, {3.1, 4.1}, {1.2, 1.6},
    {7.0, 11.0}, {2.6, 3.5}, {1.9, 2.5}, {1.85, 2.05}, {1.65, 1.85}};

/* The row's failures appended to msg (empty: none). */
static void check_case(fem_case c, char *msg, size_t size)
{
    fem_result e, f;
    size_t used = strlen(msg);
    fbf_status st = fem_run(c, FBF_MODEL_ELASTIC, FEM_COARSE, &e);
    if (st != FBF_OK)
        used += (size_t)snprintf(msg + used, size - used, "%s, elastic: %s (%s); ",
                                 fem_case_name(c), fbf_status_string(st), e.note);
    else if (!(fabs(e.error) <= elastic_tolerance[c]))
        used += (size_t)snprintf(msg + used, size - used, "%s, elastic: %g against the FEM's %g "
                                 "(%+.3f, tolerance %.2f); ", fem_case_name(c), e.value,
                                 e.reference, e.error, elastic_tolerance[c]);
    if (used >= size) return;
    st = fem_run(c, FBF_MODEL_FIBERS, FEM_COARSE, &f);
    if (st != FBF_OK) {
        snprintf(msg + used, size - used, "%s, fibers: %s (%s); ", fem_case_name(c),
                 fbf_status_string(st), f.note);
    } else {
        const double factor = fem_case_is_exponent(c)    ? f.value
                              : c >= FEM_DOME_PADDLE ? f.reference / f.value
                                                     : f.value / f.reference;
        if (!(factor >= fiber_factor[c][0] && factor <= fiber_factor[c][1]))
            snprintf(msg + used, size - used, "%s, fibers with Y = E: %.3f outside "
                     "[%.2f, %.2f]; ", fem_case_name(c), factor, fiber_factor[c][0],
                     fiber_factor[c][1]);
    }
}

/* Every row in one process: the contact rows share their runs (tests/fem_cases.c's cache). */
START_TEST(every_row)
{
    char msg[4096] = "";
    int c;
    if (TEST_LIGHT) { /* the elastic suite runs the model there at 162 */
        test_skip("fem: the validation rows' 642-vertex bodies (sanitizers, coverage)");
        return;
    }
#if !(defined(FBF_HAVE_SUITESPARSE) && FBF_HAVE_SUITESPARSE)
    /* neither model's rows touch a sparse solver: the default build's run is the one */
    test_skip("fem: the validation rows (the default build runs them)");
    return;
#endif
    for (c = 0; c < FEM_CASE_COUNT; c++) check_case((fem_case)c, msg, sizeof msg);
    ck_assert_msg(msg[0] == '\0', "%s", msg);
}
END_TEST

Suite *fem_suite(void)
{
    Suite *s = suite_create("fem");
    TCase *t = tcase_create("rows");
    tcase_set_timeout(t, 900);
    tcase_add_test(t, every_row);
    suite_add_tcase(s, t);
    return s;
}
