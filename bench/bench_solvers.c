/*
 * Section "solvers": the body's solvers on one physical case per mesh, against OpenBLAS on the
 * identical dense system.
 *
 * The case is the paper's sphere (examples/sphere.c) on each mesh: Y = gamma = 3, rho = 1, linear
 * mode, gravity -z growing by 1 per step to 10 in 10 steps; the icospheres have radius 1 and the
 * cap z >= 0.8 fixed; a real mesh is centred and scaled uniformly so that its largest bounding-box
 * side is 2 (the sphere's diameter), and the vertices in the top 10% of its z range are fixed.
 * liver-smooth takes the sphere case's loads times LIVER_SMOOTH_LOAD (bench.h, 1 since issue 20;
 * until then the step's fold test refused them on its sliver triangle 1957).
 *
 * Every (mesh, method) runs in a forked child, so that its peak resident memory (wait4's
 * ru_maxrss, which also counts CHOLMOD's and OpenBLAS's own allocations) is its own, and so that
 * a time limit (alarm) can stop it. The child repeats the case `runs` times and leaves medians in
 * shared memory:
 *   fiberfluid rows: fbf_body_get_timings of step 1 (assembly, factor), the wall clock of step 1
 *     (factor + first solve) and of steps 2..10 (linear mode: back-substitution only), and
 *     fiberfluid's own peak bytes through a counting allocator (def.allocator);
 *   OpenBLAS rows: the paper layer builds A and B (fbf_matrix_A, fbf_vector_B with gd = rho times
 *     the gravity of step 1), then LAPACKE_dgetrf and ten LAPACKE_dgetrs_work on it in place,
 *     with the rows' stride fbf_matrix_alloc gives them (n + 1 rounded up to a multiple of 8).
 * Displacements after step 1 are compared with the DENSE_LU body's (the reference answer).
 * fiberfluid rows run with OpenBLAS at 1 thread (only CHOLMOD calls it; fiberfluid's own kernels
 * are single-threaded).
 *
 * The methods are the rows of the library's solver table (src/solve.h), in its order, then the
 * two OpenBLAS references: a solver the library adds is benchmarked without an edit here.
 *
 * A row whose estimate (the last measured run of the same method scaled by N^3) is over the
 * budget of a row, or whose memory estimate is over what the machine has free, is skipped with
 * the estimate as its note.
 */
#define _DEFAULT_SOURCE /* fork, wait4, mmap MAP_ANONYMOUS, alarm */

#include "bench.h"

#include "fiberfluid/paper.h"
#include "solve.h" /* the library's solver table (fbf__solver_row_at) */

#include <lapacke.h>

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

enum { STEPS = 10, MAX_RUNS = 32 };

#define YOUNG 3.0
#define GAMMA 3.0
#define RHO 1.0
#define ROW_BUDGET 120.0 /* seconds all runs of one row may take; also the child's alarm */
/* KLU on the dense pattern grows faster than the N^3 estimate (no dense blocks: 6 s per run at
 * N = 1170, over 60 s at N = 1876 on a 2-core Xeon), so it runs only up to here. */
#define SPARSE_LU_MAX_N 1200

enum { MAX_METHODS = 16 }; /* room in a plan: the library's solvers and the references */

/* ---------------------------------------------------------------------------------------------
 * The methods: the library's solver table, then the OpenBLAS references.
 */
int method_count(void) { return fbf__solver_count() + BLAS_REFERENCES; }

/* The library's solver row of a method; NULL for an OpenBLAS reference. */
static const fbf__solver_row *method_solver(solver_method m)
{
    return m >= 0 && m < fbf__solver_count() ? fbf__solver_row_at(m) : NULL;
}

solver_method method_of_blas(blas_reference r) { return fbf__solver_count() + (int)r; }

solver_method method_of_solver(fbf_solver solver)
{
    int m;
    for (m = 0; m < fbf__solver_count(); m++)
        if (fbf__solver_row_at(m)->id == solver) return m;
    return -1;
}

/* Whether method m is the library's solver `solver`. */
static int method_is(solver_method m, fbf_solver solver)
{
    const fbf__solver_row *row = method_solver(m);
    return row && row->id == solver;
}

const char *method_name(solver_method m)
{
    static const char *references[BLAS_REFERENCES] = {"openblas_1t", "openblas_nt"};
    const fbf__solver_row *row = method_solver(m);
    const int r = m - fbf__solver_count();
    return row ? row->name : r >= 0 && r < BLAS_REFERENCES ? references[r] : "?";
}

const solver_row *solver_find(const solver_table *t, const char *mesh, solver_method m)
{
    int i;
    for (i = 0; i < t->count; i++)
        if (t->rows[i].method == m && strcmp(t->rows[i].mesh, mesh) == 0) return &t->rows[i];
    return NULL;
}

/* ---------------------------------------------------------------------------------------------
 * The cases.
 */
typedef struct bench_case {
    char name[24];
    fbf_mesh mesh;
    int *fixed; /* [N]: 1 when the vertex is fixed in x, y and z */
    int fixed_count;
    double load; /* the gravity of step k is k times this */
} bench_case;

typedef struct case_spec {
    int subdivisions; /* icosphere, or -1 for a file */
    const char *file;
    int quick;        /* part of --quick */
    double load;      /* the sphere case's loads times this */
} case_spec;

static const case_spec CASES[] = {
    {2, NULL, 1, 1.0},  {3, NULL, 0, 1.0},  {4, NULL, 0, 1.0}, {5, NULL, 0, 1.0},
    {-1, "ball.obj", 1, 1.0}, {-1, "liver2.obj", 0, 1.0}, {-1, "malleus.obj", 0, 1.0},
    {-1, "liver-smooth.obj", 0, LIVER_SMOOTH_LOAD}, {-1, "spot.obj", 0, 1.0},
};

static void bounds(const fbf_mesh *m, double lo[3], double hi[3])
{
    int i, d;
    for (d = 0; d < 3; d++) lo[d] = hi[d] = m->positions[d];
    for (i = 1; i < m->vertex_count; i++)
        for (d = 0; d < 3; d++) {
            lo[d] = fmin(lo[d], m->positions[3 * i + d]);
            hi[d] = fmax(hi[d], m->positions[3 * i + d]);
        }
}

/* Centres the mesh and scales its largest bounding-box side to 2. */
static void normalise(fbf_mesh *m)
{
    double lo[3], hi[3], side = 0.0;
    int i, d;
    bounds(m, lo, hi);
    for (d = 0; d < 3; d++) side = fmax(side, hi[d] - lo[d]);
    for (i = 0; i < m->vertex_count; i++)
        for (d = 0; d < 3; d++)
            m->positions[3 * i + d] =
                (m->positions[3 * i + d] - 0.5 * (lo[d] + hi[d])) * 2.0 / side;
}

/* Fixes the vertices with z >= zmin (all axes). */
static int fix_above(bench_case *c, double zmin)
{
    int i;
    c->fixed = calloc((size_t)c->mesh.vertex_count, sizeof *c->fixed);
    if (!c->fixed) return -1;
    for (i = 0; i < c->mesh.vertex_count; i++) {
        c->fixed[i] = c->mesh.positions[3 * i + 2] >= zmin;
        c->fixed_count += c->fixed[i];
    }
    return 0;
}

/* Loads or generates a case; on failure note says why. */
static int case_make(bench_case *c, const case_spec *s, const bench_options *o, char *note,
                     size_t size)
{
    char path[1024];
    double lo[3], hi[3];
    fbf_status st;
    memset(c, 0, sizeof *c);
    c->load = s->load;
    if (s->subdivisions >= 0) {
        st = fbf_mesh_icosphere(s->subdivisions, 1.0, NULL, &c->mesh);
        snprintf(c->name, sizeof c->name, "icosphere-%d", st == FBF_OK ? c->mesh.vertex_count : 0);
        if (st != FBF_OK) {
            snprintf(note, size, "icosphere: %s", fbf_status_string(st));
            return -1;
        }
        return fix_above(c, 0.8 - 1e-9); /* the paper's cap of height 0.2 */
    }
    snprintf(c->name, sizeof c->name, "%.*s", (int)strcspn(s->file, "."), s->file);
    snprintf(path, sizeof path, "%s/%s", o->meshes, s->file);
    st = fbf_mesh_load_obj(path, NULL, &c->mesh, note, size);
    if (st != FBF_OK) {
        if (!note[0]) snprintf(note, size, "%.200s: %s", path, fbf_status_string(st));
        return -1;
    }
    normalise(&c->mesh);
    bounds(&c->mesh, lo, hi);
    return fix_above(c, hi[2] - 0.1 * (hi[2] - lo[2]));
}

static void case_free(bench_case *c)
{
    fbf_mesh_free(&c->mesh);
    free(c->fixed);
}

/* ---------------------------------------------------------------------------------------------
 * What a child measures, and the shared memory it leaves it in.
 */
typedef struct run_times {
    double assembly, factor, first;
    double steps[STEPS - 1]; /* wall clock of steps 2..10 */
    double solves[STEPS - 1]; /* their fbf_timings.solve (OpenBLAS: the dgetrs again) */
} run_times;

typedef struct child_result {
    int runs;
    double assembly, factor, first, step, step_solve, total; /* medians */
    double elapsed;                              /* wall clock of all runs */
    double fbf_peak;                             /* bytes; -1 for OpenBLAS */
    char message[160];                           /* why it failed */
    double u[];                                  /* 3N displacements after step 1 (x y z) */
} child_result;

static void summarise(const run_times *t, int runs, child_result *r)
{
    double a[MAX_RUNS], f[MAX_RUNS], s1[MAX_RUNS], tot[MAX_RUNS], st[MAX_RUNS * (STEPS - 1)];
    double so[MAX_RUNS * (STEPS - 1)];
    int k, j;
    for (k = 0; k < runs; k++) {
        a[k] = t[k].assembly;
        f[k] = t[k].factor;
        s1[k] = tot[k] = t[k].first;
        for (j = 0; j < STEPS - 1; j++) {
            st[k * (STEPS - 1) + j] = t[k].steps[j];
            so[k * (STEPS - 1) + j] = t[k].solves[j];
            tot[k] += t[k].steps[j];
        }
    }
    r->runs = runs;
    r->assembly = median(a, runs);
    r->factor = median(f, runs);
    r->first = median(s1, runs);
    r->total = median(tot, runs);
    r->step = median(st, runs * (STEPS - 1));
    r->step_solve = median(so, runs * (STEPS - 1));
}

/* fiberfluid's own bytes, now and at most. */
typedef struct counter {
    size_t now, peak;
} counter;

enum { HEADER = 16 }; /* keeps malloc's 16-byte alignment */

static void *count_alloc(size_t size, void *user)
{
    counter *c = user;
    unsigned char *p = size <= (size_t)-1 - HEADER ? malloc(size + HEADER) : NULL;
    if (!p) return NULL;
    memcpy(p, &size, sizeof size);
    c->now += size;
    if (c->now > c->peak) c->peak = c->now;
    return p + HEADER;
}

static void count_free(void *ptr, void *user)
{
    counter *c = user;
    unsigned char *p = ptr;
    size_t size;
    if (!p) return;
    p -= HEADER;
    memcpy(&size, p, sizeof size);
    c->now -= size;
    free(p);
}

/* ---------------------------------------------------------------------------------------------
 * fiberfluid: one run of the case through fbf_body.
 */
static fbf_status body_make(const bench_case *c, fbf_solver solver, const fbf_allocator *a,
                            fbf_body **out, char *err, size_t size)
{
    fbf_body_def def = fbf_default_body_def();
    fbf_status st;
    int i;
    def.vertex_count = c->mesh.vertex_count;
    def.positions = c->mesh.positions;
    def.triangle_count = c->mesh.triangle_count;
    def.triangles = c->mesh.triangles;
    def.young[0] = def.young[1] = def.young[2] = YOUNG;
    def.surface_tension = GAMMA;
    def.density = RHO;
    def.mode = FBF_MODE_LINEAR;
    def.solver = solver;
    def.allocator = a;
    /* The paper's scheme: one solve per increment with the paper's penalty, the system the
     * OpenBLAS rows solve (the cost of exact volume and midpoint steps: bench_steps.c). */
    def.volume = FBF_VOLUME_PAPER;
    def.stepping = FBF_STEPPING_EULER;
    def.bc = FBF_BC_PENALTY;
    st = fbf_body_create_ex(&def, out, err, size);
    for (i = 0; st == FBF_OK && i < c->mesh.vertex_count; i++)
        if (c->fixed[i]) st = fbf_body_fix(*out, i, FBF_AXIS_ALL);
    return st;
}

/* Steps 1..10 with gravity k * load at step k; u (NULL: not wanted) gets the displacements of
 * step 1. */
static fbf_status body_steps(fbf_body *b, double load, run_times *t, double *u)
{
    fbf_timings tm;
    fbf_status st = FBF_OK;
    int k;
    for (k = 1; k <= STEPS && st == FBF_OK; k++) {
        const double a[3] = {0.0, 0.0, -load * k};
        double t0;
        if ((st = fbf_body_set_acceleration(b, a)) != FBF_OK) break;
        t0 = now();
        st = fbf_body_step(b, 1);
        if (k > 1) t->steps[k - 2] = now() - t0;
        else t->first = now() - t0;
        if (st == FBF_OK) fbf_body_get_timings(b, &tm);
        if (st == FBF_OK && k > 1) t->solves[k - 2] = tm.solve;
        if (st == FBF_OK && k == 1) {
            t->assembly = tm.assembly;
            t->factor = tm.factor;
            if (u) st = fbf_body_get_displacements(b, u);
        }
    }
    return st;
}

static int body_child(const bench_case *c, fbf_solver solver, int runs, child_result *r)
{
    counter mem = {0, 0};
    const fbf_allocator a = {count_alloc, count_free, &mem};
    run_times t[MAX_RUNS];
    fbf_body *b = NULL;
    fbf_status st = FBF_OK;
    double t0 = now();
    int k;
    openblas_set_num_threads(1); /* CHOLMOD's BLAS */
    for (k = 0; k < runs && st == FBF_OK; k++) {
        st = body_make(c, solver, &a, &b, r->message, sizeof r->message);
        if (st == FBF_OK) st = body_steps(b, c->load, &t[k], k == 0 ? r->u : NULL);
        if (st != FBF_OK && b)
            snprintf(r->message, sizeof r->message, "%s: %s", fbf_status_string(st),
                     fbf_body_last_error(b));
        fbf_body_destroy(b);
        b = NULL;
    }
    if (st != FBF_OK) return -1;
    r->elapsed = now() - t0;
    r->fbf_peak = (double)mem.peak;
    summarise(t, runs, r);
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * OpenBLAS: the paper's dense system of the same case, factored by dgetrf.
 */

/* The paper layer with the case's constants, fixed set and geometry (vector_S done). */
static fbf_status paper_make(const bench_case *c, fbf_paper *p)
{
    const int N = c->mesh.vertex_count;
    fbf_status st = fbf_paper_init_mesh(p, N, c->mesh.positions, c->mesh.triangle_count,
                                        c->mesh.triangles, NULL);
    int i, d;
    if (st != FBF_OK) return st;
    p->Yx = p->Yy = p->Yz = YOUNG;
    p->gamma = GAMMA;
    for (i = 0; i < N; i++)
        for (d = 0; d < 3; d++) p->Fixed[i + 1 + d * N] = c->fixed[i];
    if ((st = fbf_vector_A(p)) != FBF_OK || (st = fbf_neighborhoods(p)) != FBF_OK) return st;
    return fbf_vector_S(p);
}

/* The stride of the rows of A (fbf_matrix_alloc's: n + 1 rounded up to a multiple of 8 doubles),
 * or 0 when they are not one block of equal strides of at least n. */
static lapack_int row_stride(const fbf_paper *p)
{
    const ptrdiff_t stride = p->n > 1 ? p->A[2] - p->A[1] : p->n;
    int i;
    if (stride < p->n) return 0;
    for (i = 2; i <= p->n; i++)
        if (p->A[i] != p->A[1] + (ptrdiff_t)(i - 1) * stride) return 0;
    return (lapack_int)stride;
}

/* dgetrf, then dgetrs ten times (the factor and ten steps). fbf_matrix_alloc's rows are one
 * block with a stride lda >= n, so &A[1][1] with that lda is A^T in column-major order (the
 * padding at the end of each row is skipped): dgetrf factors A^T in place and dgetrs with 'T'
 * solves A x = B. x[0..n-1] gets the solution. */
static int lapack_steps(fbf_paper *p, lapack_int lda, double *x, run_times *t)
{
    const lapack_int n = p->n;
    lapack_int *ipiv = malloc((size_t)n * sizeof *ipiv);
    double t0;
    int k, ok;
    if (!ipiv) return -1;
    t0 = now();
    ok = LAPACKE_dgetrf(LAPACK_COL_MAJOR, n, n, &p->A[1][1], lda, ipiv) == 0;
    t->factor = now() - t0;
    for (k = 0; k < STEPS && ok; k++) {
        double dt;
        memcpy(x, p->B + 1, (size_t)n * sizeof *x);
        t0 = now(); /* _work: no NaN scan of A, which would double this memory-bound solve */
        ok = LAPACKE_dgetrs_work(LAPACK_COL_MAJOR, 'T', n, 1, &p->A[1][1], lda, ipiv, x, n) == 0;
        dt = now() - t0;
        if (k > 0) t->steps[k - 1] = t->solves[k - 1] = dt;
        else t->first = t->factor + dt;
    }
    free(ipiv);
    return ok ? 0 : -1;
}

static int blas_once(const bench_case *c, run_times *t, double *u, char *err, size_t size)
{
    const int N = c->mesh.vertex_count;
    fbf_paper p;
    fbf_status st;
    double *x = NULL, t0;
    int i, d, rc = -1;
    lapack_int lda = 0;
    memset(&p, 0, sizeof p);
    st = paper_make(c, &p);
    t0 = now();
    if (st == FBF_OK) st = fbf_matrix_A(&p);
    p.gd = RHO * c->load; /* step 1's gravity, direction -z (the default) */
    if (st == FBF_OK) st = fbf_vector_B(&p);
    t->assembly = now() - t0;
    if (st == FBF_OK) lda = row_stride(&p);
    if (st != FBF_OK) {
        snprintf(err, size, "paper layer: %s", fbf_status_string(st));
    } else if (lda == 0) {
        snprintf(err, size, "A is not one block of rows of equal stride");
    } else if (!(x = malloc((size_t)p.n * sizeof *x))) {
        snprintf(err, size, "out of memory");
    } else if (lapack_steps(&p, lda, x, t) != 0) {
        snprintf(err, size, "dgetrf or dgetrs failed");
    } else {
        for (i = 0; u && i < N; i++)
            for (d = 0; d < 3; d++) u[3 * i + d] = x[i + d * N];
        rc = 0;
    }
    free(x);
    fbf_paper_free(&p);
    return rc;
}

static int blas_child(const bench_case *c, int threads, int runs, child_result *r)
{
    run_times t[MAX_RUNS];
    double t0 = now();
    int k;
    openblas_set_num_threads(threads);
    for (k = 0; k < runs; k++)
        if (blas_once(c, &t[k], k == 0 ? r->u : NULL, r->message, sizeof r->message) != 0)
            return -1;
    r->elapsed = now() - t0;
    r->fbf_peak = -1.0;
    summarise(t, runs, r);
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * The child process.
 */
typedef struct child_outcome {
    row_status status;
    double rss_mb;
    char note[160];
} child_outcome;

static int child_main(const bench_case *c, solver_method m, int runs, int threads,
                      child_result *r)
{
    const fbf__solver_row *row = method_solver(m);
    if (row) return body_child(c, row->id, runs, r);
    return blas_child(c, m == method_of_blas(BLAS_1T) ? 1 : threads, runs, r);
}

/* Runs method m on case c in a child with an alarm of `limit` seconds; r is shared memory. */
static child_outcome run_child(const bench_case *c, solver_method m, int runs,
                               const bench_options *o, child_result *r)
{
    child_outcome out = {ROW_FAILED, 0.0, ""};
    struct rusage ru;
    int ws = 0;
    pid_t pid, got;
    memset(r, 0, sizeof *r);
    fflush(NULL);
    pid = fork();
    if (pid < 0) {
        snprintf(out.note, sizeof out.note, "fork: %s", strerror(errno));
        return out;
    }
    if (pid == 0) {
        alarm((unsigned)ROW_BUDGET);
        _exit(child_main(c, m, runs, o->blas_threads, r) == 0 ? 0 : 1);
    }
    memset(&ru, 0, sizeof ru);
    while ((got = wait4(pid, &ws, 0, &ru)) < 0 && errno == EINTR) continue;
    out.rss_mb = (double)ru.ru_maxrss / 1024.0; /* kilobytes on Linux */
    if (got < 0) {
        snprintf(out.note, sizeof out.note, "wait4: %s", strerror(errno));
    } else if (WIFSIGNALED(ws) && WTERMSIG(ws) == SIGALRM) {
        out.status = ROW_OVER_LIMIT;
        snprintf(out.note, sizeof out.note, "skipped: over limit (stopped after %.0f s)",
                 ROW_BUDGET);
    } else if (WIFSIGNALED(ws)) {
        snprintf(out.note, sizeof out.note, "killed by signal %d%s", WTERMSIG(ws),
                 WTERMSIG(ws) == SIGKILL ? " (out of memory?)" : "");
    } else if (WEXITSTATUS(ws) != 0) {
        snprintf(out.note, sizeof out.note, "failed: %.140s", r->message);
    } else {
        out.status = ROW_OK;
    }
    return out;
}

/* Peak RSS of a child that exits at once: the part of every row's RSS that is the parent's. */
static double baseline_rss(void)
{
    struct rusage ru;
    int ws;
    pid_t pid;
    fflush(NULL);
    pid = fork();
    if (pid == 0) _exit(0);
    memset(&ru, 0, sizeof ru);
    if (pid < 0 || wait4(pid, &ws, 0, &ru) < 0) return 0.0;
    return (double)ru.ru_maxrss / 1024.0;
}

/* ---------------------------------------------------------------------------------------------
 * Planning: how many runs a row gets, and whether it is skipped.
 */
typedef struct plan {
    int N[MAX_METHODS];          /* largest N measured so far per method (0: none) */
    double per_run[MAX_METHODS]; /* seconds of one run at that N */
    double free_bytes;           /* memory a child may use */
} plan;

/* Bytes the largest arrays of a method take (its factor and its assembly scratch): the sparse
 * solvers' by their id; another solver's by the shape it factors, one dense K (blocks) or the
 * paper's A; the OpenBLAS references the paper's A. */
static double memory_estimate(solver_method m, int N)
{
    const fbf__solver_row *row = method_solver(m);
    const double n = 3.0 * N + 1.0, dN = (double)N;
    if (method_is(m, FBF_SOLVER_SPARSE)) return 24.0 * dN * dN;  /* CSC, CHOLMOD's copy, L */
    if (method_is(m, FBF_SOLVER_SPARSE_LU)) return 16.0 * n * n; /* CSC and dense L + U */
    if (row && row->blocks) return 8.0 * (dN + 1) * (dN + 1);    /* one dense K (BLOCK) */
    return 8.0 * (n + 1) * (n + 1); /* the paper's A, in place (DENSE_LU, OpenBLAS) */
}

static int runs_for(const bench_options *o, int N)
{
    int r = N <= 1200 ? o->repeats : N <= 3000 ? (o->repeats < 3 ? o->repeats : 3) : 1;
    return r < MAX_RUNS ? r : MAX_RUNS;
}

/* Seconds of one run at N from the largest one measured (times grow as N^3); 0 when unknown. */
static double time_estimate(const plan *pl, solver_method m, int N)
{
    const double s = pl->N[m] ? (double)N / pl->N[m] : 0.0;
    return pl->per_run[m] * s * s * s;
}

/* Runs for a row, or 0 with a note when it is skipped. */
static int plan_runs(const plan *pl, solver_method m, int N, const bench_options *o, char *note,
                     size_t size)
{
    const double bytes = memory_estimate(m, N);
    double est;
    int runs = runs_for(o, N);
    if (m >= MAX_METHODS) {
        snprintf(note, size, "skipped: more methods than MAX_METHODS = %d", MAX_METHODS);
        return 0;
    }
    est = time_estimate(pl, m, N);
    if (method_solver(m) && !fbf_solver_available(method_solver(m)->id)) {
        snprintf(note, size, "skipped: not in this build (SUITESPARSE=0)");
        return 0;
    }
    if (method_solver(m) && method_solver(m)->max_vertices &&
        N > method_solver(m)->max_vertices) {
        snprintf(note, size, "skipped: the solver holds at most %d vertices",
                 method_solver(m)->max_vertices);
        return 0;
    }
    if (method_is(m, FBF_SOLVER_SPARSE_LU) && N > SPARSE_LU_MAX_N) {
        snprintf(note, size, "skipped: KLU on a dense pattern, run up to N = %d only "
                 "(slower than N^3 beyond)", SPARSE_LU_MAX_N);
        return 0;
    }
    if (bytes > pl->free_bytes) {
        snprintf(note, size, "skipped: needs ~%.2f GB, %.2f GB free", bytes / 1e9,
                 pl->free_bytes / 1e9);
        return 0;
    }
    if (est > ROW_BUDGET) {
        char flops[48] = "";
        if (method_is(m, FBF_SOLVER_DENSE_LU) || !method_solver(m)) /* dense LU of A */
            snprintf(flops, sizeof flops, ", %.3g flop", 2.0 / 3.0 * pow(3.0 * N + 1.0, 3.0));
        snprintf(note, size, "skipped: est. %.0f s per run (N^3 from N = %d), %.2f GB%s; "
                 "budget %.0f s", est, pl->N[m], bytes / 1e9, flops, ROW_BUDGET);
        return 0;
    }
    while (runs > 1 && runs * est > ROW_BUDGET / 2) runs--;
    return runs;
}

static void plan_learn(plan *pl, solver_method m, int N, const child_result *r)
{
    if (N < pl->N[m]) return;
    pl->N[m] = N;
    pl->per_run[m] = r->elapsed / r->runs;
}

/* ---------------------------------------------------------------------------------------------
 * Rows.
 */

/* max |u - ref| / max |ref| over 3N values. */
static double rel_diff(const double *u, const double *ref, int count)
{
    double dmax = 0.0, rmax = 0.0;
    int i;
    for (i = 0; i < count; i++) {
        dmax = fmax(dmax, fabs(u[i] - ref[i]));
        rmax = fmax(rmax, fabs(ref[i]));
    }
    return rmax > 0.0 ? dmax / rmax : dmax;
}

static solver_row *row_new(solver_table *t, const bench_case *c, solver_method m)
{
    solver_row *row;
    if (t->count >= MAX_SOLVER_ROWS) return NULL;
    row = &t->rows[t->count++];
    memset(row, 0, sizeof *row);
    snprintf(row->mesh, sizeof row->mesh, "%s", c->name);
    row->N = c->mesh.vertex_count;
    row->n = 3 * row->N + 1;
    row->method = m;
    row->fbf_mb = row->diff = -1.0;
    return row;
}

static void row_fill(solver_row *row, const child_outcome *out, const child_result *r)
{
    row->status = out->status;
    row->rss_mb = out->rss_mb;
    snprintf(row->note, sizeof row->note, "%s", out->note);
    if (out->status != ROW_OK) return;
    row->runs = r->runs;
    row->assembly = r->assembly;
    row->factor = r->factor;
    row->first = r->first;
    row->step = r->step;
    row->step_solve = r->step_solve;
    row->total = r->total;
    row->fbf_mb = r->fbf_peak >= 0.0 ? r->fbf_peak / (1024.0 * 1024.0) : -1.0;
}

/* Ratios of every measured row of the case to its OpenBLAS 1-thread row. */
static void case_ratios(solver_row *rows, int count)
{
    const solver_row *ref = NULL;
    int i;
    for (i = 0; i < count; i++)
        if (rows[i].method == method_of_blas(BLAS_1T) && rows[i].status == ROW_OK) ref = &rows[i];
    for (i = 0; ref && i < count; i++)
        if (rows[i].status == ROW_OK) {
            rows[i].ratio_first = rows[i].first / ref->first;
            rows[i].ratio_step = rows[i].step / ref->step;
        }
}

/* All methods on one case. ref (3N doubles) keeps the reference answer: DENSE_LU's, else
 * BLOCK's (the note says so). */
static int run_case(solver_table *t, const bench_case *c, const bench_options *o, plan *pl,
                    child_result *shared, double *ref)
{
    const int first_row = t->count, count3 = 3 * c->mesh.vertex_count;
    int m, have_ref = 0, rc = 0;
    for (m = 0; m < method_count(); m++) {
        solver_row *row = row_new(t, c, m);
        child_outcome out = {ROW_SKIPPED, 0.0, ""};
        int runs;
        if (!row) return -1;
        runs = plan_runs(pl, m, row->N, o, out.note, sizeof out.note);
        if (runs > 0) {
            fprintf(stderr, "  %-18s %-12s %d run(s)\n", c->name, method_name(row->method), runs);
            out = run_child(c, m, runs, o, shared);
        }
        row_fill(row, &out, shared);
        if (out.status == ROW_FAILED) rc = -1;
        if (out.status != ROW_OK) continue;
        plan_learn(pl, m, row->N, shared);
        if (!have_ref && (method_is(m, FBF_SOLVER_DENSE_LU) || method_is(m, FBF_SOLVER_BLOCK))) {
            memcpy(ref, shared->u, (size_t)count3 * sizeof *ref);
            have_ref = method_is(m, FBF_SOLVER_DENSE_LU) ? 1 : 2;
            if (have_ref == 2)
                snprintf(row->note, sizeof row->note, "reference of max diff (no dense_lu)");
            continue;
        }
        if (have_ref) row->diff = rel_diff(shared->u, ref, count3);
        if (have_ref == 2) snprintf(row->note, sizeof row->note, "max diff: vs block");
    }
    case_ratios(t->rows + first_row, t->count - first_row);
    return rc;
}

static double free_memory(void)
{
    const long pages = sysconf(_SC_AVPHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    return pages > 0 && size > 0 ? 0.8 * (double)pages * (double)size : 4e9;
}

int bench_solvers(solver_table *t, const bench_options *o)
{
    const size_t max_n = 3 * 10242 + 3; /* the largest mesh: icosphere 5 */
    const size_t bytes = sizeof(child_result) + max_n * sizeof(double);
    child_result *shared = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS,
                                -1, 0);
    double *ref = malloc(max_n * sizeof *ref);
    plan pl;
    size_t k;
    int rc = 0;

    memset(&pl, 0, sizeof pl);
    pl.free_bytes = free_memory();
    if (shared == MAP_FAILED || !ref) {
        fprintf(stderr, "solvers: cannot allocate the shared result\n");
        free(ref);
        return -1;
    }
    t->baseline_rss_mb = baseline_rss();
    fprintf(stderr, "solvers (each row in its own process):\n");
    for (k = 0; k < sizeof CASES / sizeof CASES[0]; k++) {
        bench_case c;
        char note[256] = "";
        if (o->quick && !CASES[k].quick) continue;
        if (case_make(&c, &CASES[k], o, note, sizeof note) != 0 ||
            (size_t)c.mesh.vertex_count * 3 > max_n) {
            fprintf(stderr, "solvers: %s skipped: %s\n", CASES[k].file ? CASES[k].file : c.name,
                    note[0] ? note : "too large");
            if (t->count < MAX_SOLVER_ROWS) {
                solver_row *row = row_new(t, &c, method_of_solver(FBF_SOLVER_DENSE_LU));
                snprintf(row->mesh, sizeof row->mesh, "%s", CASES[k].file ? CASES[k].file : "?");
                row->status = ROW_SKIPPED;
                snprintf(row->note, sizeof row->note, "mesh skipped: %.120s", note);
            }
            case_free(&c);
            continue;
        }
        rc |= run_case(t, &c, o, &pl, shared, ref);
        case_free(&c);
    }
    munmap(shared, bytes);
    free(ref);
    return rc;
}

/* ---------------------------------------------------------------------------------------------
 * The solver table, printed and as JSON.
 */
static void print_ratio(FILE *out, double r)
{
    if (r > 0.0) fprintf(out, " %7.3g", r);
    else fprintf(out, " %7s", "-");
}

static void row_print(const solver_row *r, FILE *out)
{
    if (r->N == 0) { /* a mesh that did not load */
        fprintf(out, "%-18s %5s %5s %-11s    -  %s\n", r->mesh, "-", "-", "-", r->note);
        return;
    }
    fprintf(out, "%-18s %5d %5d %-11s", r->mesh, r->N, r->n, method_name(r->method));
    if (r->status != ROW_OK) {
        fprintf(out, "    -  %s\n", r->note);
        return;
    }
    fprintf(out, " %4d %10.6f %10.6f %10.6f", r->runs, r->assembly, r->factor, r->first);
    print_ratio(out, r->ratio_first);
    fprintf(out, " %10.3e", r->step);
    print_ratio(out, r->ratio_step);
    fprintf(out, " %10.4g %8.1f", r->total, r->rss_mb);
    if (r->fbf_mb >= 0.0) fprintf(out, " %8.1f", r->fbf_mb);
    else fprintf(out, " %8s", "-");
    if (r->diff >= 0.0) fprintf(out, " %9.2e", r->diff);
    else fprintf(out, " %9s", method_is(r->method, FBF_SOLVER_DENSE_LU) ? "ref" : "-");
    fprintf(out, "%s%s\n", r->note[0] ? "  " : "", r->note);
}

void solver_table_print(const solver_table *t, FILE *out)
{
    int i;
    fprintf(out, "\n%-18s %5s %5s %-11s %4s %10s %10s %10s %7s %10s %7s %10s %8s %8s %9s\n",
            "mesh", "N", "n", "method", "runs", "assembly", "factor", "step 1", "x1t", "step",
            "x1t", "10 steps", "RSS", "fbf", "max diff");
    fprintf(out, "%-18s %5s %5s %-11s %4s %10s %10s %10s %7s %10s %7s %10s %8s %8s %9s\n", "", "",
            "", "", "", "[s]", "[s]", "[s]", "", "[s]", "", "[s]", "[MB]", "[MB]", "");
    for (i = 0; i < t->count; i++) {
        if (i > 0 && strcmp(t->rows[i].mesh, t->rows[i - 1].mesh) != 0) fputc('\n', out);
        row_print(&t->rows[i], out);
    }
    fprintf(out,
            "n = 3N + 1 unknowns of the paper's system. Times are medians over `runs`.\n"
            "assembly, factor: step 1's fbf_body_get_timings (OpenBLAS rows: fbf_matrix_A + "
            "fbf_vector_B, and dgetrf).\n"
            "step 1: wall clock of the first fbf_body_step (assembly + factor + first solve); "
            "OpenBLAS: dgetrf + dgetrs.\n"
            "step: wall clock of one later linear-mode step (back-substitution only), median of "
            "steps 2..10; OpenBLAS: one dgetrs.\n"
            "x1t: ratio to the same figure of openblas_1t on the same mesh (below 1: faster).\n"
            "10 steps: step 1 + steps 2..10 (OpenBLAS: dgetrf + 10 dgetrs).\n"
            "RSS: peak resident memory of the process that ran the row (wait4 ru_maxrss; %.1f MB "
            "of it is what fork hands\n  an empty child); fbf: fiberfluid's own peak through a "
            "counting allocator.\n"
            "max diff: max |u - u_dense_lu| / max |u_dense_lu| over the displacements after "
            "step 1.\n"
            "liver-smooth: gravity %g k at step k (the others k).\n",
            t->baseline_rss_mb, LIVER_SMOOTH_LOAD);
}

static const char *status_name(row_status s)
{
    static const char *names[] = {"ok", "skipped", "over_limit", "failed"};
    return names[s];
}

void solver_table_json(const solver_table *t, FILE *f)
{
    int i;
    fprintf(f, "  \"solver_baseline_rss_mb\": %.6g,\n  \"solvers\": [\n", t->baseline_rss_mb);
    for (i = 0; i < t->count; i++) {
        const solver_row *r = &t->rows[i];
        fprintf(f, "    {\"mesh\": ");
        json_string(f, r->mesh);
        fprintf(f, ", \"N\": %d, \"n\": %d, \"method\": \"%s\", \"status\": \"%s\", \"note\": ",
                r->N, r->n, method_name(r->method), status_name(r->status));
        json_string(f, r->note);
        fprintf(f,
                ", \"runs\": %d, \"assembly_s\": %.9g, \"factor_s\": %.9g, \"step1_s\": %.9g, "
                "\"step_s\": %.9g, \"step_solve_s\": %.9g, \"ten_steps_s\": %.9g, "
                "\"peak_rss_mb\": %.6g, "
                "\"fbf_peak_mb\": %.6g, \"max_rel_diff\": %.3g, \"ratio_step1_1t\": %.6g, "
                "\"ratio_step_1t\": %.6g}%s\n",
                r->runs, r->assembly, r->factor, r->first, r->step, r->step_solve, r->total,
                r->rss_mb,
                r->fbf_mb, r->diff, r->ratio_first, r->ratio_step, i + 1 < t->count ? "," : "");
    }
    fprintf(f, "  ]");
}
