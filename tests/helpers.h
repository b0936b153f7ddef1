/* Shared test helpers: a counting allocator that can fail the k-th allocation, mesh paths, body
 * defs from meshes, and the 1-based dense matrices of the LU and Cholesky tests. */
#ifndef FBF_TEST_HELPERS_H
#define FBF_TEST_HELPERS_H

#include "fiberfluid.h"

#include <stddef.h>

typedef struct test_alloc {
    long calls;        /* allocations asked for so far */
    long fail_at;      /* 1-based call number that fails; 0 never fails */
    long live;         /* blocks allocated and not yet freed */
    size_t live_bytes; /* bytes in those blocks */
    size_t peak_bytes;
} test_alloc;

/* An fbf_allocator that counts into *state and fails call number state->fail_at. */
fbf_allocator test_allocator(test_alloc *state);

/* One attempt of for_each_failing_allocation: runs the code under test with a (test_allocator of
 * *state, which fails allocation number state->fail_at; 0 fails none), checks what the case
 * needs (outputs untouched after a failure, results after a success), frees all the attempt made
 * and returns the status of the code under test. */
typedef fbf_status (*test_alloc_case_fn)(const fbf_allocator *a, test_alloc *state, void *ctx);

/* Runs the case first with no failing allocation: it must give FBF_OK, leave no block live and
 * make at most max_calls allocations. Then for k = 1 up to that count runs it with allocation k
 * failing (k one more would repeat the first run, which succeeded): each run must ask for
 * allocation k, give FBF_E_NOMEM and leave no block live. Returns the count, the number of
 * failing runs, for the caller to assert on. */
long for_each_failing_allocation(test_alloc_case_fn run, void *ctx, long max_calls);

/* A test_alloc_case_fn for a matrix allocator: ctx is a test_matrix_case; one attempt calls
 * alloc(n, a), frees the matrix with fbf_matrix_free and gives FBF_E_NOMEM for NULL. */
typedef struct test_matrix_case {
    double **(*alloc)(int n, const fbf_allocator *allocator); /* fbf_matrix_alloc, ... */
    int n;
} test_matrix_case;
fbf_status test_matrix_alloc_case(const fbf_allocator *a, test_alloc *state, void *ctx);

/* Full path of a file in the public mesh folder ($FBF_MESHES, default ../shared/meshes),
 * written into buf; returns buf. */
const char *test_mesh_path(const char *name, char *buf, size_t size);

/* The public mesh file `name` (test_mesh_path) loaded with malloc/free; the test fails, naming
 * the file and the loader's message, when it does not load. */
fbf_mesh test_load_mesh(const char *name);

/* fbf_default_body_def() with m's vertices and triangles filled in. */
fbf_body_def test_def_for_mesh(const fbf_mesh *m);

/* test_def_for_mesh with the paper's sphere material: Y = 3 on each axis, gamma = 3, mode. */
fbf_body_def test_sphere_def(const fbf_mesh *m, fbf_mode mode);

/* The paper's scheme on a def: its linearised volume row (FBF_VOLUME_PAPER), Euler in the load
 * (FBF_STEPPING_EULER), the absolute 10^9 penalty (FBF_BC_PENALTY) and, in nonlinear mode, a
 * factorization per increment (refactor_iterations = 0: the default CG path agrees with the
 * paper to its tolerance, not to rounding; suite body), for the paper's numbers and for tests
 * that pin what the paper's scheme does. */
void test_paper_scheme(fbf_body_def *def);

/* The body's fbf_step_stats (asserted). */
fbf_step_stats test_stats(const fbf_body *b);

/* Fixes all axes of each vertex with z >= zmin; the first failing status, else FBF_OK. */
fbf_status test_fix_z_at_least(fbf_body *b, const fbf_mesh *m, double zmin);

/* The body's positions, 3N doubles malloc'ed (asserted); the caller frees them. */
double *test_positions(const fbf_body *b);

/* max |x[k] - y[k]| over k < n. */
double test_max_diff(const double *x, const double *y, int n);

/* Deterministic uniform numbers in [-1, 1) (xorshift64). */
double test_uniform(unsigned long long *s);

/* fbf_matrix_alloc(n) (rows and columns 0..n), asserted non-NULL. */
double **test_new_matrix(int n);

/* n + 1 zeroed doubles (1-based), asserted non-NULL. */
double *test_new_vector(int n);

/* b[1..n] uniform in [-1, 1) from seed. */
void test_fill_vector(double *b, int n, unsigned long long seed);

/* All of rows 0..n, columns 0..n. */
void test_copy_matrix(double **dst, double *const *src, int n);

/* ||a x - b||_inf / (||a||_inf ||x||_inf), 1-based. */
double test_relative_residual(double *const *a, int n, const double *x, const double *b);

/* Rows 0..n malloc'ed one by one in reverse order (not contiguous); test_free_rows frees them. */
double **test_new_separate_rows(int n);
void test_free_rows(double **s, int n);

/* Skipped tests (tests/skips.c): a test that cannot run, in whole or in part, in this build (one
 * without SuiteSparse) says so with test_skip, and fbf-tests prints how many tests skipped what
 * after the run, so that a skip is not counted as a pass. The records go to a temporary file that
 * the forked test processes share with the runner (CK_FORK=no works the same). */
/* The runner: opens the record before the run (0 when it cannot: skips are then not counted). */
int test_skips_open(void);
/* The runner: prints "fbf-tests: N test(s) skipped in whole or in part", then each test with what
 * it skipped, one line a test; returns N. */
int test_skips_report(void);
/* In a test: records the running test (tcase_name) as skipping `what`. */
void test_skip(const char *what);
/* fbf_solver_available(id), recording "solver NAME" as skipped when it is 0 (the loops over
 * solvers call it for each solver instead of fbf_solver_available). */
int test_solver_or_skip(fbf_solver id);
/* Records every solver of the library's table that this build lacks as skipped (for the tests
 * that loop over the solvers the build has). */
void test_skip_missing_solvers(void);

/* 1 in a build under AddressSanitizer (GCC's macro, Clang's feature), else 0: for tests that
 * run a lighter case there (and report it with test_skip). */
#if defined(__SANITIZE_ADDRESS__)
#define TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TEST_UNDER_ASAN 1
#endif
#endif
#ifndef TEST_UNDER_ASAN
#define TEST_UNDER_ASAN 0
#endif

/* 1 under the sanitizers and in the coverage build (make coverage defines FBF_TEST_COVERAGE:
 * gcov's atomic counters make the dense loops of the elastic model's stiffness ten times
 * slower), else 0: for the elastic model's tests, which then take their smaller meshes (and
 * report what they leave out with test_skip). */
#if TEST_UNDER_ASAN || defined(FBF_TEST_COVERAGE)
#define TEST_LIGHT 1
#else
#define TEST_LIGHT 0
#endif

#endif
