/* The factored system behind a body or fbf_paper_solve (src/solve.c), and the solver table.
 *
 * Every solver is one row of the table and one file (src/solver_*.c). A row factors either the
 * paper's whole system A u = B of Eq. 4-7 (blocks = 0: DENSE_LU, SPARSE_LU) or the stiffness
 * blocks K_d alone (blocks = 1: BLOCK, SPARSE), in which case solve.c eliminates the pressure
 * (docs/method.md, Eq. 12). A new solver is a new fbf_solver value, a row and a file;
 * the range check, the bench and the agreement tests read the table. */
#ifndef FBF_SOLVE_H
#define FBF_SOLVE_H

#include "fiberfluid/paper.h"

#include <stddef.h>

typedef struct fbf__system fbf__system;

typedef struct fbf__solver_row {
    fbf_solver id;
    const char *name;  /* lower case, as fbf_solver_name gives it: "dense_lu", "block", ... */
    int needs_sparse;  /* 1: exists only in builds with SuiteSparse */
    int blocks;        /* 1: factors the K_d (x are N-vectors); 0: the whole A (n-vectors) */
    int max_vertices;  /* the most vertices it can hold (0: no limit but memory) */
    /* Capabilities, read instead of solver ids. */
    int preconditions; /* nonlinear increments between factorizations may go by CG
                          preconditioned with its factor (src/krylov.c): worth it where a
                          factorization costs more than the iterations */
    int dense;         /* its factor is dense: CG's products go by the dense matrix too */
    int auto_rank[2];  /* FBF_SOLVER_AUTO takes the available row of highest rank that fits,
                          [0] for a matrix with every fiber, [1] with fibers left out (sparse);
                          0: never */
    /* Factors the system of the shape in s->p (its vector_S computed, s->S and s->distinct set),
     * adding its seconds to s->timings->assembly and ->factor. Called again for a new shape. */
    fbf_status (*factor)(fbf__system *s);
    /* x[1..] becomes the solution: K_d^-1 x (blocks; d in 0..distinct-1) or A^-1 x (d unused). */
    fbf_status (*solve)(fbf__system *s, int d, double *x);
    /* The same for m >= 1 distinct vectors x[0..m-1] at once (one pass over a dense factor),
     * each with the same operations as from solve: the results agree bit for bit. */
    fbf_status (*solve_many)(fbf__system *s, int d, double *const *x, int m);
    /* Releases s->data (NULL is harmless). */
    void (*free)(fbf__system *s);
    /* NULL, or gives dst (no data yet) src's factor to share, read-only, reference-counted: a
     * factorization of either then makes a factor of its own (fbf_body_clone). */
    fbf_status (*share)(fbf__system *dst, const fbf__system *src);
    /* NULL, or for a solver whose factor lives in the paper's arrays (s->data NULL): moves them
     * into *stash and gives the paper new ones, so that a factorization leaves the old factor
     * whole (fbf__system_hold); unstash frees the paper's and puts the stash's back,
     * drop_stash frees the stash. */
    fbf_status (*stash)(fbf__system *s, void **stash);
    void (*unstash)(fbf__system *s, void *stash);
    void (*drop_stash)(fbf__system *s, void *stash);
} fbf__solver_row;

/* The rows, in fbf_solver order: fbf__solver_row_at(i) for i in [0, fbf__solver_count()). */
int fbf__solver_count(void);
const fbf__solver_row *fbf__solver_row_at(int i);
/* The row of a solver; NULL for FBF_SOLVER_AUTO and for values that are not an fbf_solver. */
const fbf__solver_row *fbf__solver_find(fbf_solver id);

/* CSC scratch of the sparse solvers: the matrix in compressed columns, 0-based. */
typedef struct fbf__csc {
    int *colptr, *rowind;
    double *values;
    size_t capacity; /* entries rowind and values hold */
} fbf__csc;

struct fbf__system {
    fbf_paper *p;           /* the paper's arrays: geometry, constants, Fixed, A */
    fbf_allocator allocator;
    fbf_timings *timings;   /* where the last factorization adds its seconds */
    const fbf__solver_row *solver; /* resolved: never AUTO */
    fbf_bc bc;
    int distinct;           /* blocks: 1 when K_x = K_y (= K_z), else Dim */
    void *data;             /* the solver's own state (its factors) */
    double *S[3];           /* [1..N] the matrix's S_d (0 where ELIMINATE removes the unknown) */
    double *Z[3];           /* [1..N] K_d^-1 S_d, the displacement per unit pressure increment
                               (every solver: the whole-system ones solve A u = e_n for it) */
    double SZ;              /* sum_d S_d . Z_d */
    double *unit;           /* [1..n] scratch of the whole-system solvers' e_n solve */
    int generation;         /* the matrix's: each factorization or update gets a new one (what
                               was solved with an older one is stale) */
    int last_generation;    /* the last one given out (a held system put back keeps its own,
                               and the next matrix still gets a new one) */
    double *row;            /* [1..N] scratch row */
    double *snap[7];        /* the matrix's geometry: X, Y, Z, |S|, S_x, S_y, S_z [1..N] */
    int *fixed;             /* [1..n-1] p->Fixed when the matrix was made (fbf__system_fixed
                               reads it: the body's fixes may change after) */
    /* Between factorizations (fbf__system_update, src/krylov.c): the matrix (snap, S, Z) is of
     * a newer shape than the factor, which only preconditions its conjugate gradients. */
    int factor_current;     /* 1: the factor is of the matrix (direct solves) */
    int factor_distinct;    /* the factor's distinct blocks */
    int z_pending;          /* Z and SZ of the matrix come with its next solve */
    int refactor_iterations; /* a CG solve needing more iterations fails (krylov_failed) */
    int krylov_failed;      /* the last solve failed for that (or a breakdown): refactor */
    long krylov_iterations; /* CG iterations, summed (the caller clears it) */
    double *last_y[3];      /* [1..N] K_d^-1 B_d of the last single solve: CG's next guess */
    double *last_z[3];      /* [1..N] the Z before the matrix changed: CG's guess for the new */
    int last_valid;         /* last_y holds a solve */
    struct fbf__krylov *krylov;
    const double *elastic_K; /* the elastic model's stiffness (the model's), else NULL: the
                                whole-system solvers assemble it (fbf__matrix_A_elastic) */
    void *stash;            /* a held system's: the paper's arrays of its factor (row->stash) */
};

/* Resolves AUTO, checks the choice (FBF_E_UNSUPPORTED without SuiteSparse), binds p. */
fbf_status fbf__system_choose(fbf__system *s, fbf_paper *p, const fbf_allocator *a,
                              fbf_solver asked, fbf_bc bc, char *err, size_t size);
/* Factors the system of the shape now in p (its vector_S computed); adds to *timings. */
fbf_status fbf__system_factor(fbf__system *s, fbf_timings *timings);
/* Makes the matrix that of the shape now in p (its vector_S computed) without factoring it:
 * the solves go by conjugate gradients preconditioned by the factor in hand (src/krylov.c).
 * Only for the solvers that factor the blocks, after a factorization with the same fixed set
 * (FBF_E_UNSUPPORTED otherwise). */
fbf_status fbf__system_update(fbf__system *s, fbf_timings *timings);
/* Solves B[1..n] in place (B becomes u, B[n] the pressure). delta[1..n-1]: increments of the
 * prescribed displacement of fixed unknowns (NULL: none), added to B under the penalty and
 * imposed exactly under ELIMINATE. */
fbf_status fbf__system_solve(fbf__system *s, double *B, const double *delta);
/* fbf__system_solve (delta NULL) for m >= 1 distinct right-hand sides B[0..m-1] at once, each
 * bit for bit what fbf__system_solve gives it: one pass over a dense factor per 8 vectors. */
fbf_status fbf__system_solve_many(fbf__system *s, double *const *B, int m);
/* col[d][1..n] = the solution for a unit load on axis d of vertex v (1-based), for d < 3 (zero
 * for d >= Dim): what fbf__system_solve_many gives those loads, bit for bit, with the
 * block solvers in one solve per distinct block instead of one per axis and block. */
fbf_status fbf__system_unit_responses(fbf__system *s, int v, double *const *col);
void fbf__system_free(fbf__system *s);
/* A step's rollback of the factor (the rule of src/body_step.c: a failed step leaves the factor it
 * started with). hold moves the factor and the matrix's arrays into *held and leaves s chosen
 * with CG's guesses (the body's state), so that the next factorization makes a new factor beside
 * it; take_back frees what s made since and puts *held back (the guesses stay for the body to
 * restore); drop frees *held. */
fbf_status fbf__system_hold(fbf__system *s, fbf__system *held);
void fbf__system_take_back(fbf__system *s, fbf__system *held);
void fbf__system_drop(fbf__system *held);
/* dst (chosen, with nothing factored) gets src's factor, shared when src's solver can share it
 * (FBF_E_UNSUPPORTED otherwise: dst factors on its own), with src's matrix arrays (S, Z, the
 * geometry, the fixes). Between factorizations (factor_current 0) dst's matrix must be made
 * anew (fbf__system_update) before it solves, as src's. */
fbf_status fbf__system_share(fbf__system *dst, const fbf__system *src);

/* For the solvers (src/solver_*.c). */
/* Vertex i (1-based) fixed in direction d in the system's matrix (its copy of p->Fixed). */
int fbf__system_fixed(const fbf__system *s, int i, int d);
/* Row i of K_d of the factored matrix's geometry, without boundary conditions, into row[1..N]
 * (fbf__stiffness_row on the snapshot). */
fbf_status fbf__system_matrix_row(const fbf__system *s, int i, int d, double *row);
/* Row (i, d) of the factored matrix's stiffness over every axis, row[1..3N] at j + e N, without
 * boundary conditions: the fiber model's K_d row in the d block (the others 0), the elastic
 * model's coupled row (fbf__elastic_row). */
fbf_status fbf__system_coupled_row(const fbf__system *s, int i, int d, double *row);
/* Column j of K_d (by symmetry, row j) with its boundary conditions, into s->row[1..N]. */
fbf_status fbf__system_block_column(fbf__system *s, int d, int j);
/* Makes room in c for `entries` entries of an n-column matrix. */
fbf_status fbf__csc_reserve(fbf__csc *c, const fbf_allocator *a, size_t entries, int n);
/* Appends the nonzeros of row[first..last] (and always the entry `diag`) to c as rows
 * (i - 1 + offset), counting in *nz. */
void fbf__csc_append(fbf__csc *c, const double *row, size_t *nz, int first, int last, int diag,
                     int offset);
void fbf__csc_free(fbf__csc *c, const fbf_allocator *a);
/* A row's solve_many as its solve called on each vector in turn (the sparse solvers'). */
fbf_status fbf__solve_each(fbf__system *s, int d, double *const *x, int m);

#endif
