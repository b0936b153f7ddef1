/* Hardening (issue 10): each finding of the outside audit, as a test that failed on the code
 * before it: the dome's sizes, an infinite accumulated pressure, unbounded and cancelled steps,
 * the fiber count past 2^31, determinism across processes, and the linear-mode drift. */
#define _POSIX_C_SOURCE 200809L

#include "helpers.h"
#include "suites.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* 65536 segments and 32769 rings wrapped an int to 65538 vertices, and the generator then wrote
 * billions of them (a heap overflow). Now refused, the mesh left zeroed; the largest domes that
 * fit still work. */
START_TEST(dome_sizes_that_overflow_are_refused)
{
    static const int sizes[][2] = {{65536, 32769}, {100000, 100000}, {100000, 10738}};
    fbf_mesh m;
    size_t k;
    for (k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        memset(&m, 0xA5, sizeof m);
        ck_assert_int_eq(fbf_mesh_dome(sizes[k][0], sizes[k][1], 1.0, 1.0, NULL, &m),
                         FBF_E_INVALID_ARGUMENT);
        ck_assert_ptr_null(m.positions);
        ck_assert_int_eq(m.vertex_count, 0);
    }
    ck_assert_int_eq(fbf_mesh_dome(1000, 10, 1.0, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 1000 * 19 + 2);
    ck_assert_int_eq(m.triangle_count, 2 * 1000 * 19);
    fbf_mesh_free(&m);
}
END_TEST

static fbf_body *octahedron_body(fbf_mesh *m, fbf_bc bc, double density, fbf_solver solver)
{
    fbf_body_def def;
    fbf_body *b = NULL;
    ck_assert_int_eq(fbf_mesh_octahedron(1.0, NULL, m), FBF_OK);
    def = test_def_for_mesh(m);
    def.bc = bc;
    def.density = density;
    def.solver = solver;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    return b;
}

/* The audit's case: each increment's solution was finite, their sum P = -inf, and the step said
 * OK (with the solvers of the whole system, DENSE_LU and SPARSE_LU; vertex 5 free in z only).
 * Now FBF_E_NOT_FINITE, the body bit-identical, the message naming the pressure. */
static void infinite_pressure(fbf_solver solver)
{
    const double a[3] = {1e308, -1, 1e30};
    fbf_mesh m;
    fbf_body *b = octahedron_body(&m, FBF_BC_ELIMINATE, 3.0, solver);
    double before[18], after[18];
    uint64_t hash;
    int i;
    for (i = 0; i < 6; i++) ck_assert_int_eq(fbf_body_fix(b, i, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(b, 5, FBF_AXIS_X | FBF_AXIS_Y), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, a), FBF_OK);
    fbf_body_get_positions(b, before);
    hash = fbf_body_state_hash(b);
    ck_assert_int_eq(fbf_body_step(b, 3), FBF_E_NOT_FINITE);
    ck_assert_msg(strstr(fbf_body_last_error(b), "pressure"), "%s", fbf_body_last_error(b));
    fbf_body_get_positions(b, after);
    ck_assert_mem_eq(before, after, sizeof before);
    ck_assert_uint_eq(fbf_body_state_hash(b), hash);
    ck_assert(fbf_body_pressure(b) == 0.0);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}

START_TEST(infinite_accumulated_pressure_fails_the_step)
{
    infinite_pressure(FBF_SOLVER_DENSE_LU);
    if (test_solver_or_skip(FBF_SOLVER_SPARSE_LU)) infinite_pressure(FBF_SOLVER_SPARSE_LU);
}
END_TEST

/* fbf_body_step(b, INT_MAX) ran for two hours; now refused at once, as is anything over the
 * def's max_increments, whose own bad values are refused at create. */
START_TEST(too_many_increments_are_refused_at_once)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b = octahedron_body(&m, FBF_BC_PENALTY, 1.0, FBF_SOLVER_AUTO);
    const double g[3] = {0, 0, -1};
    char err[256];
    ck_assert_int_eq(fbf_body_fix(b, 0, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, INT_MAX), FBF_E_INVALID_ARGUMENT);
    ck_assert_msg(strstr(fbf_body_last_error(b), "max_increments"), "%s",
                  fbf_body_last_error(b));
    ck_assert_int_eq(fbf_body_step(b, 1000001), FBF_E_INVALID_ARGUMENT);
    fbf_body_destroy(b);
    def = test_def_for_mesh(&m);
    ck_assert_int_eq(def.max_increments, 1000000);
    def.max_increments = 5;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(b, 0, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 6), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_step(b, 5), FBF_OK);
    fbf_body_destroy(b);
    def.max_increments = 0;
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(err, "max_increments"));
    fbf_mesh_free(&m);
}
END_TEST

typedef struct progress_log {
    int calls, stop_at, last_done, last_total;
} progress_log;

static int progress(int done, int total, void *user)
{
    progress_log *log = user;
    log->calls++;
    ck_assert_int_eq(done, log->calls); /* after each increment, in order */
    log->last_done = done;
    log->last_total = total;
    return done == log->stop_at;
}

static fbf_body *sphere_with_progress(fbf_mesh *m, progress_log *log)
{
    const double g[3] = {0.3, 0.0, -10.0};
    fbf_body_def def = test_sphere_def(m, FBF_MODE_LINEAR);
    fbf_body *b = NULL;
    def.progress = log ? progress : NULL;
    def.progress_user = log;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, m, 0.8 - 1e-9), FBF_OK);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    return b;
}

/* The progress callback sees each increment; a nonzero return cancels: FBF_E_CANCELLED and the
 * body as it was. Not cancelling changes nothing in the result. */
START_TEST(progress_callback_cancels_and_rolls_back)
{
    progress_log log = {0, 3, 0, 0};
    fbf_mesh m;
    fbf_body *b, *plain;
    uint64_t hash;
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    b = sphere_with_progress(&m, &log);
    plain = sphere_with_progress(&m, NULL);
    hash = fbf_body_state_hash(b);
    ck_assert_uint_eq(hash, fbf_body_state_hash(plain));
    ck_assert_int_eq(fbf_body_step(b, 10), FBF_E_CANCELLED);
    ck_assert_int_eq(log.calls, 3);
    ck_assert_int_eq(log.last_total, 10);
    ck_assert_uint_eq(fbf_body_state_hash(b), hash);
    ck_assert_msg(strstr(fbf_body_last_error(b), "increment 3 of 10"), "%s",
                  fbf_body_last_error(b));
    ck_assert_str_eq(fbf_status_string(FBF_E_CANCELLED), "cancelled");
    log.calls = 0;
    log.stop_at = 0;
    ck_assert_int_eq(fbf_body_step(b, 10), FBF_OK);
    ck_assert_int_eq(log.calls, 10);
    ck_assert_int_eq(fbf_body_step(plain, 10), FBF_OK);
    ck_assert_uint_eq(fbf_body_state_hash(b), fbf_body_state_hash(plain));
    ck_assert_uint_ne(fbf_body_state_hash(b), hash);
    fbf_body_destroy(b);
    fbf_body_destroy(plain);
    fbf_mesh_free(&m);
}
END_TEST

/* N (N - 1) / 2 was computed in int: negative from N = 65537. A 257 x 256 torus (65792
 * vertices) has 2164260736 fibers. SPARSE, whose compressed columns are counted by int, refuses
 * it with a message; AUTO takes BLOCK for it even with a cutoff. */
START_TEST(fiber_count_past_int)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b = NULL;
    char err[256];
    ck_assert_int_eq(fbf_mesh_torus(1.0, 0.4, 257, 256, NULL, &m), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 65792);
    def = test_def_for_mesh(&m);
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, err, sizeof err), FBF_OK);
    ck_assert(fbf_body_fiber_count(b) == 2164260736LL);
    fbf_body_destroy(b);
#if defined(FBF_HAVE_SUITESPARSE) && FBF_HAVE_SUITESPARSE
    def.solver = FBF_SOLVER_SPARSE;
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, err, sizeof err), FBF_E_UNSUPPORTED);
    ck_assert_msg(strstr(err, "at most 65535 vertices") && strstr(err, "65792"), "%s", err);
    ck_assert_ptr_null(b);
#else
    test_skip("solver sparse's refusal of 65792 vertices");
#endif
    fbf_mesh_free(&m);
}
END_TEST

/* The state hash: of positions, pressure and applied loads; back to a fresh body's by reset. */
START_TEST(state_hash_follows_the_state)
{
    fbf_mesh m;
    fbf_body *a, *fresh;
    uint64_t h0;
    const double f[3] = {0.1, 0, 0};
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1.0, NULL, &m), FBF_OK);
    a = sphere_with_progress(&m, NULL);
    fresh = sphere_with_progress(&m, NULL);
    h0 = fbf_body_state_hash(a);
    ck_assert_uint_ne(h0, 0);
    ck_assert_int_eq(fbf_body_step(a, 2), FBF_OK);
    ck_assert_uint_ne(fbf_body_state_hash(a), h0);
    ck_assert_int_eq(fbf_body_set_force(a, 3, f), FBF_OK); /* a target alone: not applied yet */
    ck_assert_int_eq(fbf_body_reset(a), FBF_OK);
    ck_assert_uint_eq(fbf_body_state_hash(a), h0);
    ck_assert_uint_eq(fbf_body_state_hash(fresh), h0);
    ck_assert_uint_eq(fbf_body_state_hash(NULL), 0);
    fbf_body_destroy(a);
    fbf_body_destroy(fresh);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Determinism across processes: `fbf-tests --state-hashes` prints one line per solver of the
 * same run; two processes (and this one) must print the same bits. With OPENBLAS_NUM_THREADS /
 * OMP_NUM_THREADS 1 against 2, every solver but SPARSE (whose BLAS is threaded) must agree too.
 */
static const fbf_solver hashed_solvers[] = {FBF_SOLVER_DENSE_LU, FBF_SOLVER_BLOCK,
                                            FBF_SOLVER_SPARSE, FBF_SOLVER_SPARSE_LU};
enum { HASHED = sizeof hashed_solvers / sizeof hashed_solvers[0] };

/* One line "name hash P-in-hex" per available solver into out (size bytes). */
static void state_hashes(char *out, size_t size)
{
    const double g[3] = {0.5, 0.0, -10.0}, f[3] = {0.3, -0.2, 0.1};
    size_t used = 0;
    fbf_mesh m;
    int s;
    out[0] = '\0';
    if (fbf_mesh_icosphere(2, 1.0, NULL, &m) != FBF_OK) return;
    for (s = 0; s < HASHED; s++) {
        fbf_body_def def = test_sphere_def(&m, s == 1 ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR);
        fbf_body *b = NULL;
        fbf_status st;
        if (!fbf_solver_available(hashed_solvers[s])) continue;
        def.solver = hashed_solvers[s];
        st = fbf_body_create(&def, &b);
        if (st == FBF_OK) st = test_fix_z_at_least(b, &m, 0.8 - 1e-9);
        if (st == FBF_OK) st = fbf_body_set_acceleration(b, g);
        if (st == FBF_OK) st = fbf_body_set_force(b, 40, f);
        if (st == FBF_OK) st = fbf_body_step(b, 3);
        used += (size_t)snprintf(out + used, size - used, "%s %d %016llx %a\n",
                                 fbf_solver_name(hashed_solvers[s]), (int)st,
                                 (unsigned long long)fbf_body_state_hash(b),
                                 fbf_body_pressure(b));
        fbf_body_destroy(b);
        if (used >= size) break;
    }
    fbf_mesh_free(&m);
}

int test_print_state_hashes(void)
{
    char text[1024];
    state_hashes(text, sizeof text);
    fputs(text, stdout);
    return text[0] ? 0 : 1;
}

/* The output of `env fbf-tests --state-hashes` in a new process. */
static void child_hashes(const char *env, char *out, size_t size)
{
    char command[4200], self[4096];
    ssize_t len = -1;
    FILE *f;
    size_t got;
    len = readlink("/proc/self/exe", self, sizeof self - 1);
    ck_assert_int_gt(len, 0);
    self[len] = '\0';
    snprintf(command, sizeof command, "env %s '%s' --state-hashes", env, self);
    f = popen(command, "r");
    ck_assert_ptr_nonnull(f);
    got = fread(out, 1, size - 1, f);
    out[got] = '\0';
    ck_assert_int_eq(pclose(f), 0);
}

START_TEST(same_bits_in_two_processes)
{
    char here[1024], one[1024], two[1024];
    state_hashes(here, sizeof here);
    child_hashes("", one, sizeof one);
    child_hashes("", two, sizeof two);
    ck_assert_str_eq(one, two);
    ck_assert_str_eq(one, here);
    ck_assert_ptr_nonnull(strstr(here, "block 0 "));
}
END_TEST

/* Every line but SPARSE's equal with 1 and 2 threads for OpenBLAS and OpenMP. */
START_TEST(thread_count_changes_only_sparse)
{
    char one[1024], two[1024], *l1, *l2, *s1 = NULL, *s2 = NULL;
    child_hashes("OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1", one, sizeof one);
    child_hashes("OMP_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2", two, sizeof two);
    for (l1 = strtok_r(one, "\n", &s1), l2 = strtok_r(two, "\n", &s2); l1 && l2;
         l1 = strtok_r(NULL, "\n", &s1), l2 = strtok_r(NULL, "\n", &s2))
        if (strncmp(l1, "sparse ", 7) != 0) ck_assert_str_eq(l1, l2);
    ck_assert(!l1 && !l2);
}
END_TEST

/* Found by tests/fuzz/fuzz_obj: an index past long was reported as strtol's saturated value
 * (9223372036854775807); the message now quotes the file. */
START_TEST(huge_face_index_is_quoted)
{
    char path[] = "/tmp/fbf-hardening-XXXXXX", err[256];
    fbf_mesh m;
    FILE *f;
    int fd = mkstemp(path);
    ck_assert_int_ge(fd, 0);
    f = fdopen(fd, "w");
    ck_assert_ptr_nonnull(f);
    fputs("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n", f);
    fclose(f);
    ck_assert_int_eq(fbf_mesh_load_obj(path, NULL, &m, err, sizeof err), FBF_E_BAD_MESH);
    remove(path);
    ck_assert_msg(strstr(err, "index 99999999999999999999 is out of range"), "%s", err);
    ck_assert_ptr_null(m.positions);
}
END_TEST

/* Found by tests/fuzz/fuzz_api (corpus/api/crash-klu-pivots-after-failed-step.bin): a nonlinear
 * step that fails (a re-cull leaves vertex 24 without fibers) rolls the body back bit for bit,
 * and the next steps agree with a body that never tried it: bit for bit with DENSE_LU, to
 * rounding only with SPARSE_LU, whose KLU keeps the pivot sequence of its last full factorization
 * (the failed step's) for klu_refactor (README, "Determinism"). */
static fbf_body *fuzz_dome_body(fbf_mesh *m, fbf_solver solver)
{
    fbf_body_def def;
    fbf_body *b = NULL;
    const double f[3] = {1, 0, -1};
    def = test_def_for_mesh(m);
    def.young[0] = 0.1;
    def.young[1] = 5e-7;
    def.young[2] = 2e-7;
    def.surface_tension = 7e-7;
    def.density = 0.0;
    def.mode = FBF_MODE_NONLINEAR;
    def.solver = solver;
    def.fiber_cutoff = 0.5;
    def.cull_concave = def.recull_each_step = 1;
    test_paper_scheme(&def); /* the fuzzer's path: the paper's scheme, no displacement limit */
    def.max_increment_displacement = INFINITY;
    def.fixed_stiffness = 2e-7;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(b, 0, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_force(b, 16, f), FBF_OK);
    return b;
}

static void failed_step_then_twin(fbf_solver solver, double tolerance)
{
    fbf_mesh m;
    fbf_body *a, *b;
    const double small[3] = {1e-10, 0, -1e-10}; /* Y_z = 2e-7 */
    double xa[3 * 26], xb[3 * 26], worst = 0.0, scale = 0.0;
    uint64_t before;
    int i;
    ck_assert_int_eq(fbf_mesh_dome(8, 2, 1.0, 0.2, NULL, &m), FBF_OK);
    a = fuzz_dome_body(&m, solver);
    b = fuzz_dome_body(&m, solver);
    before = fbf_body_state_hash(a);
    ck_assert_int_eq(fbf_body_step(a, 3), FBF_E_DIVERGED); /* before 0.3.0: BAD_MESH, later */
    ck_assert_msg(strstr(fbf_body_last_error(a), "inside out"), "%s", fbf_body_last_error(a));
    ck_assert_uint_eq(fbf_body_state_hash(a), before);
    ck_assert_int_eq(fbf_body_fix(a, 1, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(b, 1, FBF_AXIS_ALL), FBF_OK);
    ck_assert_int_eq(fbf_body_set_force(a, 16, small), FBF_OK); /* a load it can carry */
    ck_assert_int_eq(fbf_body_set_force(b, 16, small), FBF_OK);
    ck_assert_msg(fbf_body_step(a, 1) == FBF_OK, "%s", fbf_body_last_error(a));
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    fbf_body_get_positions(a, xa);
    fbf_body_get_positions(b, xb);
    for (i = 0; i < 3 * 26; i++) {
        worst = fmax(worst, fabs(xa[i] - xb[i]));
        scale = fmax(scale, fabs(xb[i]));
    }
    if (tolerance == 0.0) ck_assert_uint_eq(fbf_body_state_hash(a), fbf_body_state_hash(b));
    else ck_assert_double_le(worst, tolerance * scale);
    fbf_body_destroy(a);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}

START_TEST(failed_step_leaves_no_trace)
{
    failed_step_then_twin(FBF_SOLVER_DENSE_LU, 0.0);
    if (test_solver_or_skip(FBF_SOLVER_SPARSE_LU))
        failed_step_then_twin(FBF_SOLVER_SPARSE_LU, 1e-13);
}
END_TEST

/* The sphere's largest distance from rest after `cycles` cycles of g 0 -> -10 z -> 0, each half
 * a step of `increments` increments, under `stepping`; every step must succeed and keep the
 * volume. */
static double drift_after_cycles(fbf_mesh *m, fbf_stepping stepping, int cycles, int increments)
{
    const double g[3] = {0, 0, -10}, zero[3] = {0, 0, 0};
    double x[3 * 162], drift = 0.0;
    fbf_body_def def = test_sphere_def(m, FBF_MODE_LINEAR);
    fbf_body *b = NULL;
    int c, i;
    def.stepping = stepping;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    ck_assert_int_eq(test_fix_z_at_least(b, m, 0.8 - 1e-9), FBF_OK);
    for (c = 0; c < cycles; c++) {
        ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
        ck_assert_msg(fbf_body_step(b, increments) == FBF_OK, "cycle %d: %s", c,
                      fbf_body_last_error(b));
        ck_assert_int_eq(fbf_body_set_acceleration(b, zero), FBF_OK);
        ck_assert_msg(fbf_body_step(b, increments) == FBF_OK, "cycle %d: %s", c,
                      fbf_body_last_error(b));
    }
    fbf_body_get_displacements(b, x);
    for (i = 0; i < 3 * m->vertex_count; i++) drift = fmax(drift, fabs(x[i]));
    ck_assert_double_le(fabs(fbf_body_volume(b) / fbf_body_rest_volume(b) - 1.0), 1e-12);
    fbf_body_destroy(b);
    return drift;
}

/* Issue 20: linear mode is reversible. Its loads are the rest shape's, as its stiffness is, so
 * removing every load brings the body back: 10,000 cycles 0 -> g 10 -> 0 with 10 increments per
 * half cycle end within 1e-9 of the radius (measured 2.5e-12: rounding) and never fail (0.5.0:
 * 2.9e-4 per cycle, DIVERGED from cycle 262). The paper's scheme (Euler, the load on the
 * current shape each increment) is kept, and is path dependent: after 10 cycles the sphere is
 * more than 1e-3 of its radius from rest (measured 0.07 per cycle). */
START_TEST(linear_cycles_come_back_to_rest)
{
    fbf_mesh m;
    double reversible, paper;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 162);
    if (TEST_UNDER_ASAN) test_skip("linear_cycles_come_back_to_rest: 1,000 of the 10,000 cycles "
                                   "under the sanitizers");
    reversible = drift_after_cycles(&m, FBF_STEPPING_MIDPOINT, TEST_UNDER_ASAN ? 1000 : 10000, 10);
    ck_assert_msg(reversible <= 1e-9, "drift %g of the radius after the cycles", reversible);
    paper = drift_after_cycles(&m, FBF_STEPPING_EULER, 10, 10);
    ck_assert_msg(paper > 1e-3, "the paper's scheme: drift %g after 10 cycles", paper);
    fbf_mesh_free(&m);
}
END_TEST

Suite *hardening_suite(void)
{
    Suite *s = suite_create("hardening");
    TCase *t = tcase_create("hardening");
    tcase_add_test(t, dome_sizes_that_overflow_are_refused);
    tcase_add_test(t, infinite_accumulated_pressure_fails_the_step);
    tcase_add_test(t, too_many_increments_are_refused_at_once);
    tcase_add_test(t, progress_callback_cancels_and_rolls_back);
    tcase_add_test(t, fiber_count_past_int);
    tcase_add_test(t, state_hash_follows_the_state);
    tcase_add_test(t, same_bits_in_two_processes);
    tcase_add_test(t, thread_count_changes_only_sparse);
    tcase_add_test(t, huge_face_index_is_quoted);
    tcase_add_test(t, failed_step_leaves_no_trace);
    tcase_add_test(t, linear_cycles_come_back_to_rest);
    tcase_set_timeout(t, 120);
    suite_add_tcase(s, t);
    return s;
}
