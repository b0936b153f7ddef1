/* What the files of fbf-bench share: options, timing, the kernel table (bench.c), the solver
 * table (bench_solvers.c) and the targets (bench_targets.c). One program, one run. */
#ifndef FBF_BENCH_H
#define FBF_BENCH_H

#include <stdio.h>

/* OpenBLAS extensions (declared here so that a netlib cblas.h does not matter). */
void openblas_set_num_threads(int num_threads);
int openblas_get_num_threads(void);
char *openblas_get_config(void);

typedef struct bench_options {
    int quick;        /* only the small sizes */
    int repeats;      /* timed runs per measurement (median reported) */
    int blas_threads; /* OpenBLAS's default thread count, read at start-up */
    const char *meshes; /* folder of the real meshes ($FBF_MESHES, else ../shared/meshes) */
} bench_options;

/* ---------------------------------------------------------------------------------------------
 * The kernel table (sections "lu" and "cholesky" of bench.c): one operation per row.
 */
typedef struct bench_row {
    char section[24];    /* "lu", ... */
    char operation[40];  /* "decompose", "backsubstitute", ... */
    int n;               /* problem size */
    double flops;        /* floating-point operations of one run (0: not counted) */
    double fbf;          /* fiberfluid, seconds, median */
    double blas1;        /* OpenBLAS single thread, seconds, median */
    double blasn;        /* OpenBLAS default threads, seconds, median */
    double max_rel_diff; /* max |x_fbf - x_blas| / max |x_blas| */
} bench_row;

enum { MAX_ROWS = 64 };

typedef struct bench_table {
    bench_row rows[MAX_ROWS];
    int count;
} bench_table;

/* The row of a section and operation at size n, or NULL. */
const bench_row *table_find(const bench_table *t, const char *section, const char *operation,
                            int n);

/* ---------------------------------------------------------------------------------------------
 * The solver table (bench_solvers.c): one physical case (a mesh with its fixed cap under
 * gravity) per group of rows, one row per way of solving it.
 */
typedef enum solver_method {
    M_DENSE_LU,   /* fbf_body, FBF_SOLVER_DENSE_LU: the reference answer */
    M_BLOCK,      /* fbf_body, FBF_SOLVER_BLOCK */
    M_SPARSE,     /* fbf_body, FBF_SOLVER_SPARSE (CHOLMOD) */
    M_SPARSE_LU,  /* fbf_body, FBF_SOLVER_SPARSE_LU (KLU) */
    M_BLAS1,      /* the paper's dense system, LAPACKE_dgetrf + dgetrs, OpenBLAS 1 thread */
    M_BLASN,      /* the same with OpenBLAS's default thread count */
    M_COUNT
} solver_method;

typedef enum row_status {
    ROW_OK,
    ROW_SKIPPED,    /* not run: its estimate is over the budget of a row (note says why) */
    ROW_OVER_LIMIT, /* started, killed by the time limit */
    ROW_FAILED      /* an error (note says which) */
} row_status;

typedef struct solver_row {
    char mesh[24];
    int N, n;           /* vertices and unknowns of the paper's system (3N + 1) */
    solver_method method;
    row_status status;
    char note[160];
    int runs;           /* repeats behind the medians */
    /* Medians, seconds. fbf_body rows: from fbf_body_get_timings and the wall clock of each
     * fbf_body_step; OpenBLAS rows: fbf_matrix_A + fbf_vector_B, dgetrf, dgetrs. */
    double assembly;    /* step 1's assembly | the paper layer building A and B */
    double factor;      /* step 1's factorization | dgetrf */
    double first;       /* wall time of step 1 (assembly + factor + solve) | dgetrf + dgetrs */
    double step;        /* wall time of one later step (back-substitution) | one dgetrs */
    double step_solve;  /* fbf_timings.solve of such a step (back-substitution + update) */
    double total;       /* step 1 + 9 more steps (10 steps in all) | dgetrf + 10 dgetrs */
    double rss_mb;      /* peak resident memory of the process that ran it (wait4 ru_maxrss) */
    double fbf_mb;      /* fiberfluid's own peak (counting allocator); -1 for OpenBLAS rows */
    double diff;        /* max |u - u_dense_lu| / max |u_dense_lu| after step 1; -1: no reference */
    double ratio_first; /* first / first of OpenBLAS 1 thread; 0: no reference */
    double ratio_step;  /* step / step of OpenBLAS 1 thread */
} solver_row;

enum { MAX_SOLVER_ROWS = 96 };

/* Largest max diff that is still "the same answer" (the penalty 10^9 limits agreement). */
#define SAME_ANSWER 1e-8

typedef struct solver_table {
    solver_row rows[MAX_SOLVER_ROWS];
    int count;
    double baseline_rss_mb; /* peak RSS of a child that does nothing: what fork hands it */
} solver_table;

const char *method_name(solver_method m);
/* The row of mesh name and method, or NULL. */
const solver_row *solver_find(const solver_table *t, const char *mesh, solver_method m);
/* Runs every case; returns nonzero when a row failed (skips and time limits are not failures). */
int bench_solvers(solver_table *t, const bench_options *o);
void solver_table_print(const solver_table *t, FILE *out);
void solver_table_json(const solver_table *t, FILE *f);

struct bench_target; /* below */

/* ---------------------------------------------------------------------------------------------
 * The culling table (bench_cull.c): concave fiber culling, BVH against brute force.
 */
typedef struct cull_row_t {
    char mesh[24];
    int N, triangles;
    double kept_fraction; /* kept fibers / N(N-1)/2 */
    double bvh;           /* seconds, median of the repeats; < 0: failed */
    double brute;         /* seconds, one run; < 0: not run (note says why) */
    int same;             /* BVH and brute force kept bit-identical sets */
    char note[64];
} cull_row_t;

typedef struct cull_table {
    cull_row_t rows[16];
    int count;
} cull_table;

int bench_cull(cull_table *t, const bench_options *o);
void cull_table_print(const cull_table *t, FILE *out);
void cull_table_json(const cull_table *t, FILE *f);
/* Appends targets e1 (liver-smooth culled in < 10 s) and e2 (>= 20x brute force); new count. */
int cull_targets(const cull_table *t, struct bench_target *out, int count);

/* ---------------------------------------------------------------------------------------------
 * Targets (bench_targets.c): PASS / FAIL lines from both tables.
 */
typedef struct bench_target {
    char id[8];       /* "a", "b", "c1", ... */
    char text[512];   /* what was measured, with the numbers */
    int verdict;      /* 1 PASS, 0 FAIL, -1 not measured in this run */
    double value;     /* the measured figure compared with limit */
    double limit;
} bench_target;

enum { MAX_TARGETS = 8 };

/* Fills out[0..] from both tables; returns the count. */
int targets_evaluate(const bench_table *kernels, const solver_table *solvers,
                     const bench_options *o, bench_target *out);
void targets_print(const bench_target *t, int count, FILE *out);
void targets_json(const bench_target *t, int count, FILE *f);

/* ---------------------------------------------------------------------------------------------
 * Helpers (bench.c).
 */
double now(void);                         /* monotonic seconds */
double median(double *t, int count);      /* sorts t */
void json_string(FILE *f, const char *s); /* quoted, '"', '\\' and controls become '_' */

#endif
