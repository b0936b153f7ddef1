/* What the files of fbf-bench share. One program, one run:
 *   bench.c          the driver: options, the order of the sections, the JSON file
 *   bench_harness.c  timing (now, median), the kernel table, the machine facts, JSON strings
 *   bench_kernels.c  the kernel sections "lu" and "cholesky" against LAPACK
 *   bench_solvers.c  the solver table: the library's solvers and OpenBLAS on whole cases
 *   bench_cull.c     the culling table
 *   bench_steps.c    the step table: one increment by volume and stepping scheme (issue 11)
 *   bench_contact.c  the contact table: increments of two plates pressing a sphere (issue 12)
 *   bench_interactive.c  the interactive table: drag frames, new fixes and nonlinear increments
 *                    against the paths they replace (issue 13)
 *   bench_targets.c  the targets, PASS or FAIL */
#ifndef FBF_BENCH_H
#define FBF_BENCH_H

#include "fiberfluid.h"

#include <stdio.h>

/* OpenBLAS extensions (declared here so that a netlib cblas.h does not matter). */
void openblas_set_num_threads(int num_threads);
int openblas_get_num_threads(void);
char *openblas_get_config(void);

/* liver-smooth's loads, in the solvers' and the interactive sections: the sphere case's gravity
 * (and drag forces) times this. 1 since issue 20: before, the step's fold test refused the
 * sphere's loads on its triangle 1957 (vertices 1535 1537 59, a sliver on a crease folded back
 * at rest), and the rows ran at 0.02 of them. */
#define LIVER_SMOOTH_LOAD 1.0

typedef struct bench_options {
    int quick;        /* only the small sizes */
    int repeats;      /* timed runs per measurement (median reported) */
    int blas_threads; /* OpenBLAS's default thread count, read at start-up */
    const char *meshes; /* folder of the real meshes ($FBF_MESHES, else ../shared/meshes) */
    const char *section; /* --section: only this section ("solvers", ...); NULL: every one */
} bench_options;

/* ---------------------------------------------------------------------------------------------
 * The kernel table (bench_harness.c), filled by the kernel sections (bench_kernels.c): one
 * operation per row.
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

void table_add(bench_table *t, const char *section, const char *operation, int n, double flops,
               double fbf, double blas1, double blasn, double max_rel_diff);
/* The row of a section and operation at size n, or NULL. */
const bench_row *table_find(const bench_table *t, const char *section, const char *operation,
                            int n);
void table_print(const bench_table *t, const bench_options *o, FILE *out);
void table_json(const bench_table *t, FILE *f); /* "rows": [...] */

/* Runs every kernel section; returns nonzero when one failed. */
int bench_kernels(bench_table *t, const bench_options *o);

/* ---------------------------------------------------------------------------------------------
 * The machine (bench_harness.c).
 */
typedef struct machine_info {
    char system[256]; /* uname: sysname release machine */
    char cpu[256];    /* "model name" of /proc/cpuinfo */
    int cores;        /* logical processors in /proc/cpuinfo */
    char blas[256];   /* openblas_get_config() */
    char simd[64];    /* vector extensions fiberfluid's LU can use here */
    double memory_gb; /* physical memory */
} machine_info;

void machine_read(machine_info *m);
void machine_print(const machine_info *m, const bench_options *o, FILE *out);
void machine_json(const machine_info *m, const bench_options *o, FILE *f); /* "machine": {...} */

/* ---------------------------------------------------------------------------------------------
 * The solver table (bench_solvers.c): one physical case (a mesh with its fixed cap under
 * gravity) per group of rows, one row per way of solving it.
 */
/* A method is a way of solving a case: methods 0 .. fbf__solver_count() - 1 are the library's
 * solvers, one per row of its solver table (src/solve.h) in its order, so a new solver of the
 * library is a new method here; the two OpenBLAS references follow. */
typedef int solver_method;

typedef enum blas_reference {
    BLAS_1T, /* the paper's dense system, LAPACKE_dgetrf + dgetrs, OpenBLAS 1 thread */
    BLAS_NT, /* the same with OpenBLAS's default thread count */
    BLAS_REFERENCES
} blas_reference;

int method_count(void);
const char *method_name(solver_method m);            /* "dense_lu", ..., "openblas_nt"; "?" */
solver_method method_of_solver(fbf_solver solver);   /* -1: not in the library's table */
solver_method method_of_blas(blas_reference r);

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
 * The elastic table (bench_elastic.c): the elastic model's create, first step and increment
 * against the dense LU of the same order.
 */
typedef struct elastic_row_t {
    int N;
    double create, first, increment; /* seconds; < 0: failed */
    double lu, blas, solve;          /* fbf_lu_decompose, dgetrf, one back-substitution */
} elastic_row_t;

typedef struct elastic_table {
    elastic_row_t rows[4];
    int count;
} elastic_table;

int bench_elastic(elastic_table *t, const bench_options *o);
void elastic_table_print(const elastic_table *t, FILE *out);
void elastic_table_json(const elastic_table *t, FILE *f);

/* ---------------------------------------------------------------------------------------------
 * The step table (bench_steps.c): seconds per increment of fbf_body_step by volume and stepping
 * scheme, on icospheres in linear and nonlinear mode.
 */
typedef enum step_scheme {
    STEP_PLAIN,    /* FBF_VOLUME_PAPER + FBF_STEPPING_EULER: the paper's increment */
    STEP_EXACT,    /* FBF_VOLUME_EXACT + FBF_STEPPING_EULER */
    STEP_MIDPOINT, /* FBF_VOLUME_PAPER + FBF_STEPPING_MIDPOINT */
    STEP_DEFAULT,  /* FBF_VOLUME_EXACT + FBF_STEPPING_MIDPOINT: the library's defaults */
    STEP_SCHEMES
} step_scheme;

typedef struct step_row {
    char mesh[24];
    int N;
    fbf_mode mode;
    step_scheme scheme;
    int increments;           /* K of each timed fbf_body_step */
    int runs;                 /* timed steps behind the best */
    double per_increment;     /* seconds, best of step / K; < 0: not measured (note says why) */
    double ratio;             /* per_increment / the plain scheme's on the same mesh and mode */
    double volume_iterations; /* fbf_step_stats per increment */
    double refactorizations;  /* fbf_step_stats per increment */
    double volume_error;      /* fbf_step_stats.volume_error after the step */
    char note[160];
} step_row;

enum { MAX_STEP_ROWS = 16 };

typedef struct step_table {
    step_row rows[MAX_STEP_ROWS];
    int count;
} step_table;

/* Runs every mesh, mode and scheme; returns nonzero when a step failed. */
int bench_steps(step_table *t, const bench_options *o);
const char *step_scheme_name(step_scheme s); /* "plain", "exact", "midpoint", "default"; "?" */
void step_table_print(const step_table *t, FILE *out);
void step_table_json(const step_table *t, FILE *f);
/* Appends targets f1 and f2 (exact volume <= 1.5x the plain increment in linear mode, N = 642
 * and 2562); new count. */
int step_targets(const step_table *t, const bench_options *o, struct bench_target *out,
                 int count);

/* ---------------------------------------------------------------------------------------------
 * The contact table (bench_contact.c): two plates squeezing an icosphere in linear mode, one row
 * per level of active contact vertices; seconds per increment.
 */
typedef struct contact_row {
    char mesh[24];
    int N;
    int level;          /* the active vertices aimed at (50, 100, 200, 400) */
    double travel;      /* each plate's travel from touching, after the row's increments */
    int active;         /* both plates' active vertices after the best pressing increment */
    int iterations;     /* its active-set iterations (fbf_tool_contact.iterations) */
    int runs;           /* pressing increments behind the best */
    double plain;       /* seconds, best fbf_body_step(1) of the body without tools */
    double pressing;    /* seconds, best pressing increment, columns known; < 0: not measured */
    double solve;       /* its fbf_timings.solve */
    double ratio;       /* pressing / plain */
    double first;       /* seconds, the pressing increment with no column known (factor not
                           counted) */
    int first_active;   /* its active vertices */
    double saves;       /* first / pressing */
    double squeeze;     /* seconds of the squeeze increments that led to this level */
    double touch;       /* seconds of the mesh's first squeeze increment (the plates touch: every
                           candidate's columns are solved); 0: not run */
    int touch_active;   /* its active vertices */
    int unlimited;      /* column_cache_bytes = SIZE_MAX (else the default) */
    char note[160];
} contact_row;

enum { MAX_CONTACT_ROWS = 12 };

typedef struct contact_table {
    contact_row rows[MAX_CONTACT_ROWS];
    int count;
} contact_table;

/* Runs both meshes (--quick: 642 at one level); returns nonzero when an increment failed. */
int bench_contact(contact_table *t, const bench_options *o);
void contact_table_print(const contact_table *t, FILE *out);
void contact_table_json(const contact_table *t, FILE *f);
/* Appends target g1 (a pressing paddle increment at N = 642 with ~100 contact vertices <= 5x a
 * plain linear increment); new count. */
int contact_targets(const contact_table *t, const bench_options *o, struct bench_target *out,
                    int count);

/* ---------------------------------------------------------------------------------------------
 * The interactive table (bench_interactive.c, issue 13): one path of a frame or an increment per
 * row, against the path it replaces (or a target's reference) measured in the same run.
 */
typedef enum interactive_case {
    IA_NONLINEAR_VS_REFACTOR, /* liver2 nonlinear drag frame: CG vs refactoring every increment */
    IA_NONLINEAR_VS_LINEAR,   /* the same CG frame vs the linear frame (target h1) */
    IA_MIDPOINT_VS_REFACTOR,  /* nonlinear increment at N = 2562, midpoint: CG vs refactoring */
    IA_MIDPOINT_VS_FACTOR,    /* the same CG increment vs one factorization (target h2) */
    IA_EULER_VS_REFACTOR,     /* the same with Euler stepping */
    IA_EULER_VS_FACTOR,       /* (target h3) */
    IA_FIX_VS_DRAG,           /* a drag frame with one new fix vs a plain drag frame (h4) */
    IA_FIX_VS_REFACTOR,       /* the same frame vs fix + fbf_body_refactor + frame */
    IA_FIX_VS_SOLVE,          /* the same frame vs a plain frame of the solve path */
    IA_COLUMNS_LIVER,         /* linear drag frame from columns vs the solve path, liver-smooth
                                 (--quick: liver2) (h5) */
    IA_COLUMNS_SPHERE,        /* the same on the 10242 sphere, not in --quick (h6) */
    IA_CASES
} interactive_case;

typedef struct interactive_row {
    interactive_case kind;
    char mesh[24];
    int N;
    char path[48];          /* what the row measures */
    char against[48];       /* the path it replaces, or the target's reference */
    int runs;               /* timed frames behind the medians */
    double seconds;         /* median of the path, s; < 0: not measured (note says why) */
    double reference;       /* median of `against`, s */
    double ratio;           /* seconds / reference */
    double diff;            /* max |x - x_against| / max |u_against| over the timed frames; < 0:
                               not compared (different physics) */
    double factorizations;  /* fbf_step_stats of the path, per frame */
    double iterations;      /* krylov_iterations per frame */
    double column_solves;   /* column_solves per frame */
    double assembly, factor, solve; /* the path's fbf_timings per frame, s */
    char note[200];
} interactive_row;

enum { MAX_INTERACTIVE_ROWS = 16 };

typedef struct interactive_table {
    interactive_row rows[MAX_INTERACTIVE_ROWS];
    int count;
} interactive_table;

/* Runs every case (--quick: the small meshes); returns nonzero when a step failed. */
int bench_interactive(interactive_table *t, const bench_options *o);
void interactive_table_print(const interactive_table *t, FILE *out);
void interactive_table_json(const interactive_table *t, FILE *f);
/* Appends targets h1 .. h6 (issue 13: nonlinear frame <= 3x linear; CG increment <= 1/10 of a
 * factorization, midpoint and Euler; a frame with a new fix <= 2x a plain one; drag frames
 * <= 0.1 ms on liver-smooth and <= 1 ms at N = 10242); new count. */
int interactive_targets(const interactive_table *t, const bench_options *o,
                        struct bench_target *out, int count);

/* ---------------------------------------------------------------------------------------------
 * The haptic table (bench_haptic.c): ticks of fbf_haptic_force on a pressed sphere, target h7.
 */
typedef struct haptic_row {
    char mesh[24];
    int N;
    double active;     /* active rows, mean over the ticks */
    int candidates;    /* rows of the last model */
    long changes;      /* rows that joined or left, over the ticks */
    int exact;         /* every tick solved its contact problem exactly */
    double tick, p99, worst; /* seconds: median, 99th percentile, largest tick; < 0: not run */
    double torque_tick; /* seconds, median tick that also computes the torque */
    double sync;       /* seconds, median fbf_haptic_sync */
    double plain;      /* seconds, best plain linear increment of the body */
    double ratio;      /* tick / plain */
    char note[160];
} haptic_row;

typedef struct haptic_table {
    haptic_row rows[2];
    int count;
} haptic_table;

int bench_haptic(haptic_table *t, const bench_options *o);
void haptic_table_print(const haptic_table *t, FILE *out);
void haptic_table_json(const haptic_table *t, FILE *f);
/* Appends target h7 (the median tick <= 20 us at N = 642 and 10242). */
int haptic_targets(const haptic_table *t, const bench_options *o, struct bench_target *out,
                   int count);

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

enum { MAX_TARGETS = 32 };

/* Fills out[0..] from both tables; returns the count. */
int targets_evaluate(const bench_table *kernels, const solver_table *solvers,
                     const bench_options *o, bench_target *out);
void targets_print(const bench_target *t, int count, FILE *out);
void targets_json(const bench_target *t, int count, FILE *f);

/* ---------------------------------------------------------------------------------------------
 * Helpers (bench_harness.c).
 */
double now(void);                         /* monotonic seconds */
double median(double *t, int count);      /* sorts t */
void json_string(FILE *f, const char *s); /* quoted, '"', '\\' and controls become '_' */

#endif
