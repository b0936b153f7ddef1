/* fbf_body_step: loads applied in increments (docs/method.md, "Loading in steps"), each solved with
 * the paper's routines. Linear mode factors the rest-shape matrix once; nonlinear mode rebuilds and
 * refactors it from the current shape every increment. A failure rolls the body back. */
#include "body.h"

#include "assembly.h"
#include "common.h"
#include "reactions.h"
#include "cull.h"
#include "step_checks.h"
#include "timer.h"
#include "volume.h"

#include <math.h>
#include <string.h>

static void swap(double **a, double **b)
{
    double *t = *a;
    *a = *b;
    *b = t;
}

static double *axis(fbf_body *b, int d) { return d == 0 ? b->p.X : d == 1 ? b->p.Y : b->p.Z; }

/* Puts the rest shape into p.X/Y/Z (and back): linear mode's matrix is of the rest shape. */
static void swap_rest(fbf_body *b)
{
    swap(&b->p.X, &b->rest[0]);
    swap(&b->p.Y, &b->rest[1]);
    swap(&b->p.Z, &b->rest[2]);
    b->p.X0 = b->rest[0];
    b->p.Y0 = b->rest[1];
    b->p.Z0 = b->rest[2];
}

/* K_d is a weighted graph Laplacian (every pair of vertices has a fiber, unless a cutoff leaves
 * some out) plus the fixed diagonals, so the system is singular when a direction has no fixed
 * vertex (docs/method.md, "Structure worth knowing"). With tools, such an axis gets a pin: one
 * vertex fixed in the factor only, whose axis the contact problem moves as a rigid translation
 * (src/contact.c). Returns the first axis that no fix and no tool holds, or -1. */
static int unfixed_axis(fbf_body *b)
{
    int d, i, unfixed[3];
    for (d = 0; d < 3; d++) {
        for (i = 1; i <= b->N && b->p.Fixed[i + d * b->N] != 1; i++) continue;
        unfixed[d] = i > b->N;
        if (unfixed[d] && !b->tools_used) return d; /* refused: the body stays as it was */
    }
    for (d = 0; d < 3; d++)
        if (unfixed[d] && !b->pin[d]) {
            b->pin[d] = 1;
            b->p.Fixed[1 + d * b->N] = FBF__PIN;
            b->factored = 0;
        }
    return -1;
}

/* The elastic model resists no rigid motion (src/elastic.h: its K has all six as null vectors,
 * where the fibers resist turning), so its fixes must hold the rotations too: the Gram matrix of
 * the three rotations about the rest centroid (and of the translations along axes with a fix)
 * over the fixed axes must be regular. Pins (tools' floating axes) hold translations only. */
static int rotations_held(const fbf_body *b)
{
    const int N = b->N;
    double c[3] = {0, 0, 0}, g[6][6], scale = 0.0;
    int modes[6], m = 0, i, d, a, k, j;
    for (i = 1; i <= N; i++)
        for (d = 0; d < 3; d++) c[d] += b->rest[d][i] / N;
    for (a = 0; a < 6; a++) {
        for (i = 1; a < 3 && i <= N && b->p.Fixed[i + a * N] != 1; i++) continue;
        if (a >= 3 || i <= N) modes[m++] = a; /* translation a is held by a fix: a mode */
    }
    memset(g, 0, sizeof g);
    for (i = 1; i <= N; i++)
        for (d = 0; d < 3; d++) {
            const double r[3] = {(b->rest[0][i] - c[0]) / b->extent,
                                 (b->rest[1][i] - c[1]) / b->extent,
                                 (b->rest[2][i] - c[2]) / b->extent};
            double v[6];
            if (b->p.Fixed[i + d * N] != 1) continue;
            for (a = 0; a < 6; a++) /* mode a's component d: e_a, or (e_(a-3) x r)_d */
                v[a] = a < 3 ? (a == d) : (a - 3 == (d + 2) % 3   ? -r[(d + 1) % 3]
                                           : a - 3 == (d + 1) % 3 ? r[(d + 2) % 3]
                                                                  : 0.0);
            for (a = 0; a < m; a++)
                for (k = 0; k < m; k++) g[a][k] += v[modes[a]] * v[modes[k]];
        }
    for (a = 0; a < m; a++) scale = fmax(scale, g[a][a]);
    for (a = 0; a < m; a++) { /* Cholesky: every pivot above rounding of the largest entry */
        for (k = 0; k < a; k++) {
            for (j = 0; j < k; j++) g[a][k] -= g[a][j] * g[k][j];
            g[a][k] /= g[k][k];
        }
        for (j = 0; j < a; j++) g[a][a] -= g[a][j] * g[a][j];
        if (!(g[a][a] > 1e-10 * scale)) return 0;
        g[a][a] = sqrt(g[a][a]);
    }
    return 1;
}

/* FBF_E_SINGULAR (with the message) when an axis has no fix and no tool holds the body, or an
 * elastic body's fixes do not hold its rotations. */
static fbf_status check_held(fbf_body *b)
{
    const int k = unfixed_axis(b);
    if (k < 0 && b->sys.elastic_K && !rotations_held(b)) {
        fbf__message(b->error, sizeof b->error, "the system is singular: the elastic body can "
                     "turn about an axis its fixes do not hold (an elastic solid resists no rigid "
                     "motion); fix three vertices not on a line, or the axes of symmetry planes");
        return FBF_E_SINGULAR;
    }
    if (k < 0) return FBF_OK;
    fbf__message(b->error, sizeof b->error, "the system is singular: no vertex is fixed in %c "
                 "and no tool holds the body; fix at least one per axis (fbf_body_fix) to stop "
                 "rigid motion", "xyz"[k]);
    return FBF_E_SINGULAR;
}

/* ---------------------------------------------------------------------------------------------
 * The factor a step or refactor starts with is put back when it fails (so that the body then
 * computes as one that never tried it, bit for bit): its first factorization moves the factor in
 * hand aside (fbf__system_hold) and makes a new one beside it. Twice the factor's memory while such
 * a call runs.
 */

static void begin_transaction(fbf_body *b)
{
    b->in_transaction = 1;
    b->factored_at_start = b->factored;
}

static void end_transaction(fbf_body *b, fbf_status st)
{
    if (b->holding && st != FBF_OK) {
        fbf__system_take_back(&b->sys, &b->held);
        b->factored = b->factored_at_start; /* the columns of the factor back are its own (each
                                               matrix has its generation): they stay */
    } else if (b->holding) {
        fbf__system_drop(&b->held);
    }
    b->holding = b->in_transaction = 0;
}

static fbf_status factor(fbf_body *b)
{
    fbf_status st;
    if (b->in_transaction && !b->holding) {
        if ((st = fbf__system_hold(&b->sys, &b->held)) != FBF_OK) return st;
        b->holding = 1;
    }
    st = fbf__system_factor(&b->sys, &b->timings);
    if (st == FBF_OK) b->now.stats.refactorizations++;
    b->factored = st == FBF_OK;
    return st;
}

/* ---------------------------------------------------------------------------------------------
 * The planner: how a step and each of its increments are solved (which matrix, whether by the
 * response columns, which fixes are rows on the factor, whether a corrector is taken) is decided
 * here and nowhere else; the rest of the file carries the plan out.
 */

typedef enum matrix_path {
    MATRIX_IN_HAND, /* linear mode: the rest shape's factor for good */
    MATRIX_FACTOR,  /* nonlinear mode: factor the shape's matrix */
    MATRIX_ITERATE  /* nonlinear mode: the shape's matrix by CG on the factor in hand */
} matrix_path;

typedef struct plan {
    matrix_path predictor, corrector; /* the matrix of each of the increment's solves */
    int columns;        /* its solves may go by the loaded vertices' response columns (a drag
                           frame: which vertices, and whether few enough, is the solve's) */
    int take_corrector; /* the scheme (or the tolerance) takes a corrector that would not merely
                           repeat the predictor */
} plan;

/* Nonlinear mode: CG on the factor in hand (src/krylov.c) where the solver's factor is worth
 * preconditioning with (its row's capability; the sparse factorizations cost less than CG's
 * iterations, whose preconditioner solves go one vector at a time), one of the fixed set is
 * there, and no tool needs columns of the shape's own matrix. */
static matrix_path matrix_path_of(const fbf_body *b, int factored)
{
    if (b->mode != FBF_MODE_NONLINEAR) return MATRIX_IN_HAND;
    return b->refactor_iterations > 0 && factored && b->sys.solver->preconditions &&
                   !b->tools_used
               ? MATRIX_ITERATE
               : MATRIX_FACTOR;
}

/* Linear mode's loads are the rest shape's, as its stiffness is (docs/method.md, "Linear mode is
 * reversible"): the hydrostatic load's depths h_i and S_i (Eq. 4) are the rest shape's, so each
 * increment's right-hand side is the change of one fixed linear function of the loads, and the
 * shape at any load is one point whatever the path (removing every load gives back the rest
 * shape). Under FBF_STEPPING_EULER, the paper's scheme, they are the current shape's (each
 * increment's load on the shape it starts from, as the paper steps: path dependent). */
static int rest_loads(const fbf_body *b)
{
    return b->mode == FBF_MODE_LINEAR && b->stepping != FBF_STEPPING_EULER;
}

/* Linear mode without tools, the acceleration and the density not changing (or on the rest
 * shape, rest_loads): the increment's
 * right-hand side (forces, supports, the volume row) does not depend on the shape it is taken
 * on, and the matrix is the rest shape's, so the corrector would repeat the predictor bit for
 * bit (estimate 0). A drag frame skips it. */
static int load_ignores_shape(const fbf_body *b, const double accel[3])
{
    return b->mode == FBF_MODE_LINEAR && !b->tools_used &&
           (rest_loads(b) || (b->now.density.applied == b->now.density.target &&
                              accel[0] == b->now.accel.applied[0] &&
                              accel[1] == b->now.accel.applied[1] &&
                              accel[2] == b->now.accel.applied[2]));
}

/* The increment's plan, accel its acceleration at its end. The corrector's matrix is of the
 * factor the predictor leaves (it factors when it does not iterate). */
static plan plan_increment(const fbf_body *b, const double accel[3])
{
    plan pl;
    pl.predictor = matrix_path_of(b, b->factored);
    pl.corrector = matrix_path_of(b, b->factored || pl.predictor == MATRIX_FACTOR);
    pl.columns = b->mode == FBF_MODE_LINEAR && !b->tools_used &&
                 b->columns.cap >= fbf__columns_block_bytes(b->N);
    pl.take_corrector = (b->stepping != FBF_STEPPING_EULER || b->tolerance > 0.0) &&
                        !load_ignores_shape(b, accel);
    return pl;
}

/* At a step's start, with a factor in hand: whether the fixes changed since it was made can be
 * held as rows on it (linear mode's new fixes, src/constraints.c), *m of them; else the step
 * refactors. A freed axis, a changed pin, nonlinear mode, tools (or a removed tool's contact
 * forces still to release: the volume direction then holds contacts, not rows), more than
 * FBF__MAX_CONSTRAINTS axes of the host's fixes or FBF__MAX_GRAB_CONSTRAINTS of grabs, or
 * FBF_BC_PENALTY (where a factored fix gives way by its load / fixed_stiffness and a row would
 * hold it exactly: a body and its clone, which factors its fixes, would differ) refactor. */
static int plan_fixes(const fbf_body *b, int *m)
{
    int r, grabbed = 0;
    *m = 0;
    for (r = 1; r < b->p.n; r++) {
        const int had = b->sys.fixed[r], has = b->p.Fixed[r];
        int grab;
        if (had == has) continue; /* (first: a drag frame's scan, which no division may slow) */
        grab = b->now.grab_of && b->now.grab_of[(r - 1) % b->N] >= 0;
        if (b->mode != FBF_MODE_LINEAR || b->tools_used || b->now.contact_force || had != 0 ||
            has != 1 || b->sys.bc != FBF_BC_ELIMINATE)
            return 0;
        if (grab ? ++grabbed > FBF__MAX_GRAB_CONSTRAINTS : *m - grabbed >= FBF__MAX_CONSTRAINTS)
            return 0;
        ++*m;
    }
    return 1;
}

/* The matrix of the shape now in p for a solve of the plan's path. */
static fbf_status matrix_of_shape(fbf_body *b, matrix_path path)
{
    if (path == MATRIX_IN_HAND) return FBF_OK;
    return path == MATRIX_ITERATE ? fbf__system_update(&b->sys, &b->timings) : factor(b);
}

/* ---------------------------------------------------------------------------------------------
 * Drag frames (docs/method.md, Eq. 13): in linear mode the solution of loads on k vertices is
 * the combination of their response columns (src/columns.c), 3 k (n + 1) multiply-adds instead
 * of a solve pair over the factor (N^2 per distinct block, twice). Worth it while k is small
 * against N.
 */
enum { COLUMN_SHARE = 16 }; /* at most N / COLUMN_SHARE loaded vertices */

/* The load raw[3] of vertex v (1-based) as the solve takes it: 0 on the axes whose load goes to
 * a support (ELIMINATE replaces a fixed unknown's by its prescribed increment, zero here).
 * Returns whether it is nonzero. */
static int load_of(const fbf_body *b, int v, const double raw[3], double f[3])
{
    int d;
    for (d = 0; d < 3; d++) {
        const int r = v + d * b->N, factored = b->sys.fixed[r] != 0;
        /* a factored fix's as the solve treats it; a new one's (a constraint) goes to its
         * support, as a factored fix's would (src/constraints.c) */
        f[d] = (factored && b->sys.bc == FBF_BC_ELIMINATE) || (!factored && b->p.Fixed[r] == 1)
                   ? 0.0
                   : raw[d];
    }
    return f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0;
}

/* The increment's load on vertex v (b->rhs), as the solve takes it. */
static int vertex_load(const fbf_body *b, int v, double f[3])
{
    const double raw[3] = {b->rhs[v], b->rhs[v + b->N], b->rhs[v + 2 * b->N]};
    return load_of(b, v, raw, f);
}

/* Whether a solve the plan lets go by columns does: no factored support moving (a moving row,
 * such as a grab's, moves by the rows after the solve: src/constraints.c), and few loaded
 * vertices whose columns the cache can hold together; they go to b->loaded[0..k-1]. */
static int by_columns(fbf_body *b, int *k)
{
    const size_t bytes = fbf__columns_block_bytes(b->N);
    double f[3];
    int v, i;
    *k = 0;
    for (i = 1; b->now.shifts_set && i < b->p.n; i++)
        if (b->delta[i] != 0.0 && b->sys.fixed[i] != 0) return 0;
    for (v = 1; v <= b->N; v++) {
        const double *r = b->rhs + v;
        if ((r[0] == 0.0 && r[b->N] == 0.0 && r[2 * b->N] == 0.0) || !vertex_load(b, v, f))
            continue; /* (the scan is a frame's: the cheap test first) */
        if (*k >= b->N / COLUMN_SHARE || (size_t)(*k + 1) * bytes > b->columns.cap) return 0;
        b->loaded[(*k)++] = v;
    }
    return 1;
}

/* p->B = sum over the loaded vertices of their load times their columns, plus the volume
 * row's dV times the response to it (u = Z / SZ, P = 1 / SZ). */
static fbf_status solve_by_columns(fbf_body *b, int k)
{
    const int N = b->N, n = b->p.n;
    const size_t len = (size_t)n + 1;
    double *restrict u = b->p.B, f[3];
    const double dV = b->rhs[n];
    int j, d, i;
    memset(u, 0, len * sizeof *u);
    for (j = 0; j < k; j++) {
        const int v = b->loaded[j];
        const double *col;
        fbf_status st;
        vertex_load(b, v, f);
        if ((st = fbf__columns_get(&b->columns, &b->sys, &b->allocator, v, &col)) != FBF_OK)
            return st;
        for (i = 1; i <= n; i++) u[i] += f[0] * col[i] + f[1] * col[len + i] + f[2] * col[2 * len + i];
    }
    if (dV != 0.0) {
        for (d = 0; d < 3; d++)
            for (i = 1; i <= N; i++) u[i + d * N] += dV * b->sys.Z[d][i] / b->sys.SZ;
        u[n] += dV / b->sys.SZ;
    }
    b->now.stats.column_solves++;
    return FBF_OK;
}

/* fbf__system_solve of p->B, refactoring on the shape when conjugate gradients did not
 * converge within refactor_iterations (p->B again from b->rhs, its loads). */
static fbf_status system_solve(fbf_body *b, const plan *pl)
{
    const double *delta = b->now.shifts_set ? b->delta : NULL;
    fbf_status st;
    int loaded;
    fbf__constraints_drop_loads(fbf__body_ctx(b), b->p.B);
    if (pl->columns && by_columns(b, &loaded) && loaded == 1 && fbf__frame_possible(b)) {
        b->frame_vertex = b->loaded[0]; /* a lean frame: try_increment takes it (no u in B) */
        return FBF_OK;
    }
    if (pl->columns && by_columns(b, &loaded)) st = solve_by_columns(b, loaded);
    else st = fbf__system_solve(&b->sys, b->p.B, delta);
    if (st == FBF_OK) return fbf__constraints_apply(fbf__body_ctx(b), b->p.B, delta);
    if (!b->sys.krylov_failed) return st;
    b->sys.krylov_failed = 0;
    if ((st = factor(b)) != FBF_OK) return st;
    memcpy(b->p.B, b->rhs, ((size_t)b->p.n + 1) * sizeof *b->p.B);
    return fbf__system_solve(&b->sys, b->p.B, delta);
}

static fbf_status factor_rest_shape(fbf_body *b)
{
    fbf_status st, back;
    swap_rest(b);
    st = fbf__body_geometry(b);
    if (st == FBF_OK) st = factor(b);
    swap_rest(b);
    back = fbf__body_geometry(b); /* the current shape's S_i again, after a failure too */
    if (st == FBF_OK) st = back;
    if (st == FBF_OK) b->factored = 1;
    return st;
}

/* The factor a step starts with: linear mode's of the rest shape, made again when there is none
 * or the fixes changed in a way constraints do not cover (src/constraints.c; always when
 * `now`, with any new fix: fbf_body_refactor); nonlinear mode's is dropped when the fixes
 * changed (the first increment factors). */
static fbf_status prepare_factor(fbf_body *b, int now)
{
    int refactor = !b->factored, m = 0;
    fbf_status st;
    b->constraints.m = 0;
    if (!refactor) refactor = !plan_fixes(b, &m);
    if (!refactor && (st = fbf__constraints_hold(fbf__body_ctx(b), m, &refactor)) != FBF_OK)
        return st;
    if (now && b->constraints.m) refactor = 1;
    if (!refactor) return FBF_OK;
    b->constraints.m = 0;
    if (b->mode == FBF_MODE_LINEAR) return factor_rest_shape(b);
    b->factored = 0;
    return FBF_OK;
}

/* B of one increment, fraction f of what remains of each load, on the current geometry:
 * dF + (p(a_new) - p(a_old)) S_i (Eq. 4). Moving supports are the solver's (src/solve.c). */
/* out[i] = f (target[3i] - applied[3i]) for i < n: one axis of the 3-vectors per vertex
 * (restrict: the arrays are distinct, so the loop need not reload). */
static void gap(double *restrict out, const double *restrict target,
                const double *restrict applied, double f, int n)
{
    int i;
    for (i = 0; i < n; i++) out[i] = f * (target[3 * i] - applied[3 * i]);
}

/* applied[k] += f (target[k] - applied[k]) for k < n; f = 1 (the last increment) lands on the
 * target exactly, which the sum does only to a unit in the last place of the larger. */
static void move_toward(double *restrict applied, const double *restrict target, double f,
                        size_t n)
{
    size_t k;
    if (f == 1.0) {
        memcpy(applied, target, n * sizeof *applied);
        return;
    }
    for (k = 0; k < n; k++) applied[k] += f * (target[k] - applied[k]);
}

/* What a load reaches at the end of an increment of fraction f (exactly the target at f = 1). */
static double toward(double applied, double target, double f)
{
    return f == 1.0 ? target : applied + f * (target - applied);
}

/* The acceleration reaches accel_new and the density does not change within the increment. */
static int hydrostatic_unchanged(const fbf_body *b, const double accel_new[3], double f)
{
    return accel_new[0] == b->now.accel.applied[0] && accel_new[1] == b->now.accel.applied[1] &&
           accel_new[2] == b->now.accel.applied[2] &&
           toward(b->now.density.applied, b->now.density.target, f) == b->now.density.applied;
}

static void increment_rhs(fbf_body *b, double f, double accel_new[3])
{
    fbf_paper *p = &b->p;
    const int N = b->N;
    double *force[3] = {p->ForceX, p->ForceY, p->ForceZ};
    int d;
    for (d = 0; d < 3 && b->now.forces_set; d++)
        gap(force[d] + 1, b->now.force.target + d, b->now.force.applied + d, f, N);
    p->gd = 0.0;
    fbf_vector_B(p); /* forces only: cannot fail on finite targets */
    for (d = 0; d < 3; d++)
        accel_new[d] = toward(b->now.accel.applied[d], b->now.accel.target[d], f);
    /* the hydrostatic load rho h(a) moves as the pair: from the applied density and
     * acceleration to where both are at the increment's end (fbf_body_set_density); a pair that
     * does not move adds nothing (two passes less in a drag frame) */
    if (hydrostatic_unchanged(b, accel_new, f)) return;
    if (rest_loads(b))
        fbf__add_pressure_change_of(p, b->model->rest, b->model->rest_S, accel_new,
                                    b->now.accel.applied,
                                    toward(b->now.density.applied, b->now.density.target, f),
                                    b->now.density.applied, p->B);
    else
        fbf__add_pressure_change(p, accel_new, b->now.accel.applied,
                                 toward(b->now.density.applied, b->now.density.target, f),
                                 b->now.density.applied, p->B);
}

/* delta[i + dN] = the increment of the prescribed displacement of vertex i, axis d. */
static void shift_increment(fbf_body *b, double f)
{
    int d;
    for (d = 0; d < 3 && b->now.shifts_set; d++)
        gap(b->delta + 1 + d * b->N, b->now.shift.target + d, b->now.shift.applied + d, f, b->N);
}

static void advance_loads(fbf_body *b, double f, const double accel_new[3])
{
    const size_t n3 = 3 * (size_t)b->N;
    if (b->now.forces_set) move_toward(b->now.force.applied, b->now.force.target, f, n3);
    if (b->now.shifts_set) move_toward(b->now.shift.applied, b->now.shift.target, f, n3);
    memcpy(b->now.accel.applied, accel_new, sizeof b->now.accel.applied);
    /* as increment_rhs's */
    b->now.density.applied = toward(b->now.density.applied, b->now.density.target, f);
}

/* The first of n doubles that is not finite, or -1. */
static long first_non_finite(const double *x, size_t n)
{
    size_t k;
    for (k = 0; k < n; k++)
        if (!fbf__is_finite(x[k])) return (long)k;
    return -1;
}

/* ---------------------------------------------------------------------------------------------
 * One increment (docs/method.md, "Stepping schemes"): the paper's solve on the current shape
 * (Euler in the load), or a predictor and a corrector from the shape half-way along it (the
 * midpoint rule, second order); then the exact volume, and the checks that the result is still
 * a body.
 */

typedef struct increment {
    double f;         /* the fraction of what remains of each load it applies */
    double accel[3];  /* the applied acceleration at its end */
    double volume;    /* the target volume at its end */
    double pressure0; /* the pressure at its start */
    double estimate;  /* max |corrector - predictor| / extent; 0 when not computed */
    plan plan;        /* how it is solved (plan_increment) */
    int frame;        /* taken as a lean drag frame (src/body_frame.c) */
    int full_check;   /* a frame whose fold check took every face */
} increment;

/* p->B becomes the increment's solution (u, dP) on the shape now in p (its geometry current):
 * nonlinear mode factors this shape's matrix first. */
static fbf_status solve_on_shape(fbf_body *b, increment *inc, matrix_path path)
{
    fbf_paper *p = &b->p;
    fbf_status st;
    double t0;
    int i;
    if ((st = matrix_of_shape(b, path)) != FBF_OK) return st;
    t0 = fbf__seconds();
    increment_rhs(b, inc->f, inc->accel);
    p->B[p->n] = inc->volume - b->now.volume.applied; /* the volume row asks for dV (Eq. 5) */
    memcpy(b->rhs, p->B, ((size_t)p->n + 1) * sizeof *p->B); /* for the reactions */
    b->timings.assembly += fbf__seconds() - t0;
    t0 = fbf__seconds();
    shift_increment(b, inc->f);
    st = system_solve(b, &inc->plan);
    for (i = 1; st == FBF_OK && !b->frame_vertex && i <= p->n; i++)
        if (!fbf__is_finite(p->B[i])) st = FBF_E_NOT_FINITE;
    if (st == FBF_OK && b->now.contact_force) /* the tools push */
        st = fbf__contact_solve(fbf__body_ctx(b));
    b->timings.solve += fbf__seconds() - t0;
    return st;
}

/* p's positions = the increment's start + scale u, u[1..3N] as the system orders it. */
static void move_from_start(fbf_body *b, const double *u, double scale)
{
    double *s[3] = {b->p.X, b->p.Y, b->p.Z};
    int i, d;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= b->N; i++) s[d][i] = b->start[d][i] + scale * u[i + d * b->N];
}

static void remember_start(fbf_body *b, increment *inc)
{
    const double *normals[3] = {b->p.PerpendicularFaceX, b->p.PerpendicularFaceY,
                                b->p.PerpendicularFaceZ};
    const size_t F = (size_t)b->p.NFaces + 1;
    int d;
    for (d = 0; d < 3; d++) {
        memcpy(b->start[d], axis(b, d), ((size_t)b->N + 1) * sizeof(double));
        if (!b->frame.stale_geometry) /* else made if the increment is no frame */
            memcpy(b->start_normals[d], normals[d], F * sizeof(double));
    }
    inc->pressure0 = b->now.pressure;
}

/* The increment is no frame but started on a frame's stale geometry: the start's, before the
 * shape moves (no corrector in a body where frames are possible: load_ignores_shape). */
static fbf_status start_geometry(fbf_body *b)
{
    const double *normals[3] = {b->p.PerpendicularFaceX, b->p.PerpendicularFaceY,
                                b->p.PerpendicularFaceZ};
    fbf_status st;
    int d;
    if (!b->frame.stale_geometry) return FBF_OK;
    if ((st = fbf__body_geometry(b)) != FBF_OK) return st;
    for (d = 0; d < 3; d++)
        memcpy(b->start_normals[d], normals[d], ((size_t)b->p.NFaces + 1) * sizeof(double));
    return FBF_OK;
}

/* Back to the increment's start (its shape passed the geometry before). */
static void undo_increment(fbf_body *b, const increment *inc)
{
    int d;
    for (d = 0; d < 3; d++) memcpy(axis(b, d), b->start[d], ((size_t)b->N + 1) * sizeof(double));
    b->now.pressure = inc->pressure0;
    if (inc->frame) b->frame.stale_geometry = 1; /* p's geometry is a frame's: not read */
    else fbf__body_geometry(b);
}

/* The largest |corrector - predictor| over the vertices, over the extent (tolerance). */
static double error_estimate(const fbf_body *b)
{
    const int N = b->N;
    double worst = 0.0;
    int i, d;
    for (i = 1; i <= N; i++) {
        double r2 = 0.0;
        for (d = 0; d < 3; d++) {
            const double e = b->p.B[i + d * N] - b->predictor[i + d * N];
            r2 += e * e;
        }
        if (r2 > worst) worst = r2;
    }
    return sqrt(worst) / b->extent;
}

/* The shape half-way along the predictor. With exact volume it is put back on V = V_target
 * (half-way between the increment's two targets) as the step will put the result: the
 * corrector's slope must be taken on the path the projected step follows, else the projection
 * and the midpoint rule together are only first order. The pressure of that projection is not
 * kept (the half-way shape only gives the corrector its S, h and matrix). */
static fbf_status move_half_way(fbf_body *b, const increment *inc)
{
    const double pressure = b->now.pressure;
    fbf_status st;
    move_from_start(b, b->predictor, 0.5);
    if (b->volume != FBF_VOLUME_EXACT) return FBF_OK;
    st = fbf__keep_volume(fbf__body_ctx(b), 0.5 * (b->now.volume.applied + inc->volume), 0,
                          &b->now.stats.volume_iterations);
    b->now.pressure = pressure;
    return st;
}

/* p->B = the increment's solution by the def's stepping scheme; inc->estimate set when the
 * corrector was computed (midpoint, or any scheme with a tolerance). */
static fbf_status solve_by_scheme(fbf_body *b, increment *inc)
{
    const size_t bytes = ((size_t)b->p.n + 1) * sizeof(double);
    fbf_status st;
    /* the contact's last solve sums the volume Newton's direction in its pass (src/contact.c) */
    b->contact.volume_next = b->volume == FBF_VOLUME_EXACT && !inc->plan.take_corrector;
    st = solve_on_shape(b, inc, inc->plan.predictor); /* Euler on the shape now */
    b->contact.volume_next = b->volume == FBF_VOLUME_EXACT;
    inc->estimate = 0.0;
    if (st != FBF_OK || !inc->plan.take_corrector) return st;
    memcpy(b->predictor, b->p.B, bytes);
    if ((st = move_half_way(b, inc)) != FBF_OK || (st = fbf__body_geometry(b)) != FBF_OK ||
        (st = solve_on_shape(b, inc, inc->plan.corrector)) != FBF_OK)
        return st;
    inc->estimate = error_estimate(b);
    if (b->stepping == FBF_STEPPING_EULER) memcpy(b->p.B, b->predictor, bytes);
    return FBF_OK;
}

/* The pressure and positions are finite, or FBF_E_NOT_FINITE naming the first that is not. */
static fbf_status check_finite_state(fbf_body *b)
{
    const double *axes[3] = {b->p.X + 1, b->p.Y + 1, b->p.Z + 1};
    long k;
    int d;
    if (!fbf__is_finite(b->now.pressure))
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "the accumulated pressure is %g",
                              b->now.pressure);
    for (d = 0; d < 3; d++)
        if ((k = first_non_finite(axes[d], (size_t)b->N)) >= 0)
            return fbf__body_fail(b, FBF_E_NOT_FINITE, "vertex %ld's %c position is %g", k,
                                  "xyz"[d], axes[d][k]);
    return FBF_OK;
}

static const char *remedy(const fbf_body *b)
{
    if (b->tolerance > 0.0) /* the adaptive step halves before it reports */
        return "halving the increment down to 1/max_increments of the step did not avoid it: "
               "the load is more than this body can carry";
    return b->mode == FBF_MODE_LINEAR
               ? "take more increments, set a tolerance, or use FBF_MODE_NONLINEAR (linear mode "
                 "keeps the rest shape's stiffness)"
               : "take more increments or set a tolerance (fbf_body_def.tolerance)";
}

/* The increment's result is still a body: no vertex ran away, no triangle inverted, and under
 * the paper's volume row the volume stayed within a factor FBF__PAPER_VOLUME_BAND of its
 * target. FBF_E_DIVERGED naming the vertex or face otherwise. */
#define FBF__PAPER_VOLUME_BAND 2.0
static fbf_status check_runaway(fbf_body *b, int v, double moved)
{
    if (!(moved <= b->max_move))
        return fbf__body_fail(b, FBF_E_DIVERGED, "vertex %d moved %.3g (%.3g of the body's "
                              "extent) in one increment, more than max_increment_displacement "
                              "allows: %s", v - 1, moved, moved / b->extent, remedy(b));
    return FBF_OK;
}

static fbf_status check_inverted(fbf_body *b, int k)
{
    if (k < 0) return FBF_E_BAD_MESH;
    if (k == 0) return FBF_OK;
    return fbf__body_fail(b, FBF_E_DIVERGED, "triangle %d turned inside out (vertices %d %d "
                          "%d): %s", k - 1, b->p.V[1][k] - 1, b->p.V[2][k] - 1,
                          b->p.V[3][k] - 1, remedy(b));
}

static fbf_status check_still_a_body(fbf_body *b, const increment *inc)
{
    double moved;
    const int v = fbf__furthest_moved(&b->p, b->start, &moved);
    fbf_status st = check_runaway(b, v, moved);
    if (st == FBF_OK)
        st = check_inverted(b, fbf__first_inverted_face(&b->p, b->model->face_neighbours,
                                                        b->rest, b->start_normals, b->start,
                                                        b->now.winding, b->next_winding));
    if (st != FBF_OK) return st;
    if (b->volume == FBF_VOLUME_PAPER) {
        const double ratio = fbf__paper_volume(&b->p) / inc->volume;
        if (!(ratio >= 1.0 / FBF__PAPER_VOLUME_BAND && ratio <= FBF__PAPER_VOLUME_BAND))
            return fbf__body_fail(b, FBF_E_DIVERGED, "the volume is %.3g times its target under"
                                  " the paper's linearised volume row: use FBF_VOLUME_EXACT",
                                  ratio);
    }
    return FBF_OK;
}

/* p->B becomes the shape and pressure now (from the increment's start), moved[1..n] how far
 * they are from what p->B held (the volume Newton's move; moved may be b->predictor, free by
 * then). */
static void measure_move(fbf_body *b, const increment *inc, double *moved)
{
    const int N = b->N;
    int i, d;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= N; i++) {
            const double now = axis(b, d)[i] - b->start[d][i];
            moved[i + d * N] = now - b->p.B[i + d * N];
            b->p.B[i + d * N] = now;
        }
    moved[b->p.n] = b->now.pressure - inc->pressure0 - b->p.B[b->p.n];
    b->p.B[b->p.n] = b->now.pressure - inc->pressure0;
}

/* The exact volume; with tools, alternated with the contact until the volume Newton (which
 * holds the pushed vertices) has moved no other vertex into a tool. */
static fbf_status keep_volume(fbf_body *b, const increment *inc)
{
    int round;
    for (round = 0;; round++) {
        double depth;
        fbf_status st = fbf__keep_volume(fbf__body_ctx(b), inc->volume, 1,
                                         &b->now.stats.volume_iterations);
        if (st != FBF_OK || !b->now.contact_force) return st;
        if ((st = fbf__contact_penetration(fbf__body_ctx(b), &depth)) != FBF_OK) return st;
        if (depth <= 1e-9 * b->extent) return FBF_OK;
        if (round == 10)
            return fbf__body_fail(b, FBF_E_DIVERGED, "the volume and the tools do not agree: "
                                  "a vertex stays %.3g inside a tool; take more increments",
                                  depth);
        measure_move(b, inc, b->predictor);
        if ((st = fbf__contact_resolve(fbf__body_ctx(b))) != FBF_OK) return st;
        move_from_start(b, b->p.B, 1.0);
        b->now.pressure = inc->pressure0 + b->p.B[b->p.n];
    }
}

/* The increment as a lean frame (src/body_frame.c): positions, pressure and volume, then the
 * checks of check_still_a_body on what can have moved. */
static fbf_status take_frame(fbf_body *b, increment *inc)
{
    double f[3], moved;
    int far;
    fbf_status st;
    inc->frame = 1;
    vertex_load(b, b->frame_vertex, f);
    st = fbf__frame_take(b, b->frame_vertex, f, b->rhs[b->p.n], inc->volume, &far, &moved);
    if (st == FBF_OK) st = check_runaway(b, far, moved);
    if (st == FBF_OK) st = check_inverted(b, fbf__frame_first_inverted(b, &inc->full_check));
    return st;
}

/* Takes the increment inc->f from the current state: on success p holds its result (loads not
 * yet advanced: commit_increment); on failure the body is back at the increment's start. */
static fbf_status try_increment(fbf_body *b, increment *inc)
{
    fbf_status st;
    double t0;
    int d;
    b->vol.known = NAN; /* until this increment's volume Newton */
    b->frame_vertex = 0;
    inc->frame = 0;
    for (d = 0; d < 3; d++)
        inc->accel[d] = toward(b->now.accel.applied[d], b->now.accel.target[d], inc->f);
    inc->volume = toward(b->now.volume.applied, b->now.volume.target, inc->f);
    inc->plan = plan_increment(b, inc->accel);
    if (b->tools_used) fbf__body_pose_tools(b, inc->f);
    if (b->recull && (st = fbf__body_cull(b, b->error, sizeof b->error)) != FBF_OK)
        return st; /* folds drop fibers; the state is untouched */
    if (!fbf__frame_possible(b) && (st = fbf__body_fresh_geometry(b)) != FBF_OK) return st;
    remember_start(b, inc);
    st = solve_by_scheme(b, inc);
    t0 = fbf__seconds();
    if (st == FBF_OK && b->frame_vertex) {
        st = take_frame(b, inc);
        if (st != FBF_OK) undo_increment(b, inc);
        b->timings.solve += fbf__seconds() - t0;
        return st;
    }
    if (st == FBF_OK) st = start_geometry(b);
    if (st == FBF_OK) {
        move_from_start(b, b->p.B, 1.0);
        b->now.pressure = inc->pressure0 + b->p.B[b->p.n];
        st = check_finite_state(b);
    }
    if (st == FBF_OK && b->volume == FBF_VOLUME_EXACT) st = keep_volume(b, inc);
    if (st == FBF_OK && (st = fbf__body_geometry(b)) == FBF_OK) /* S_i, h_i of the new shape */
        st = check_still_a_body(b, inc);
    if (st != FBF_OK) undo_increment(b, inc);
    b->timings.solve += fbf__seconds() - t0;
    return st;
}

/* The loads advance to the increment's end; they must stay finite. */
static fbf_status commit_increment(fbf_body *b, const increment *inc)
{
    const size_t n3 = 3 * (size_t)b->N;
    fbf_status st;
    long k;
    int i, d;
    if (b->now.contact_force) { /* what the supports hold inside the tools, at the end */
        fbf_step_stats *s = &b->now.stats;
        st = fbf__contact_blocked(fbf__body_ctx(b), &s->tool_blocked_vertices,
                                  &s->tool_blocked_depth);
        if (st != FBF_OK) return st;
    }
    for (d = 0; d < 3 && b->mode != FBF_MODE_LINEAR; d++) /* the increment's displacement, for
                                                              nonlinear mode's reactions */
        for (i = 1; i <= b->N; i++) b->predictor[i + d * b->N] = axis(b, d)[i] - b->start[d][i];
    st = fbf__reactions_add(fbf__body_ctx(b), b->predictor, b->now.pressure - inc->pressure0);
    if (st != FBF_OK)
        return st;
    advance_loads(b, inc->f, inc->accel);
    if (inc->frame) {
        fbf__frame_commit_windings(b, inc->full_check);
    } else {
        memcpy(b->now.winding, b->next_winding, 3 * (size_t)b->p.NFaces);
        fbf__frame_forget(b); /* the shape moved by no frame */
    }
    b->now.volume.applied = inc->volume;
    if (b->now.contact_force) fbf__body_commit_contact(b);
    b->now.stats.increments++;
    if (inc->estimate > b->now.stats.max_error) b->now.stats.max_error = inc->estimate;
    if ((k = first_non_finite(b->now.accel.applied, 3)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "the applied acceleration's %c is %g",
                              "xyz"[k], b->now.accel.applied[k]);
    if (b->now.forces_set && (k = first_non_finite(b->now.force.applied, n3)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "the applied force on vertex %ld is not "
                              "finite", k / 3);
    if (b->now.shifts_set && (k = first_non_finite(b->now.shift.applied, n3)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "the prescribed displacement of vertex "
                              "%ld is not finite", k / 3);
    return FBF_OK;
}

static fbf_status report_progress(fbf_body *b, int done, int total)
{
    if (!b->progress || !b->progress(done, total, b->progress_user)) return FBF_OK;
    return fbf__body_fail(b, FBF_E_CANCELLED, "cancelled by the progress callback after "
                          "increment %d of %d", done, total);
}

/* The increments as asked: increment k takes 1/(increments - k) of what remains (equal steps,
 * exact at the end). */
static fbf_status fixed_increments(fbf_body *b, int increments)
{
    fbf_status st = FBF_OK;
    increment inc;
    int k;
    for (k = 0; st == FBF_OK && k < increments; k++) {
        inc.f = 1.0 / (increments - k);
        if ((st = try_increment(b, &inc)) == FBF_OK && (st = commit_increment(b, &inc)) == FBF_OK)
            st = report_progress(b, k + 1, increments);
    }
    return st;
}

/* An attempt that a smaller increment may fix. */
static int halvable(fbf_status st) { return st == FBF_E_DIVERGED || st == FBF_E_BAD_MESH; }

/* Adaptive increments (tolerance > 0): sizes h as fractions of the whole step, starting at and
 * never above 1/increments; an attempt whose estimate exceeds the tolerance, or that diverges,
 * is taken again at h/2; after an easy one (estimate <= tolerance/4: the estimate is Euler's
 * local error, O(h^2)) h doubles. At most max_increments attempts. */
static fbf_status adaptive_increments(fbf_body *b, int increments)
{
    const double h0 = 1.0 / increments, h_min = 1.0 / b->max_increments;
    double h = h0, remaining = 1.0;
    int attempts = 0;
    while (remaining > 0.0) {
        const int last = h >= remaining * (1.0 - 1e-9);
        increment inc;
        fbf_status st;
        if (++attempts > b->max_increments)
            return fbf__body_fail(b, FBF_E_DIVERGED, "the tolerance %g was not met within "
                                  "max_increments = %d attempts (%d accepted, at %.3g of the "
                                  "step): raise the tolerance or max_increments", b->tolerance,
                                  b->max_increments, b->now.stats.increments, 1.0 - remaining);
        inc.f = last ? 1.0 : h / remaining;
        st = try_increment(b, &inc);
        if (st == FBF_OK && inc.estimate > b->tolerance) undo_increment(b, &inc);
        if ((st == FBF_OK && inc.estimate > b->tolerance) || halvable(st)) {
            b->now.stats.rejected++;
            if ((h *= 0.5) < h_min) return st != FBF_OK ? st : fbf__body_fail(b,
                FBF_E_DIVERGED, "the tolerance %g needs increments below 1/max_increments "
                "= 1/%d of the step", b->tolerance, b->max_increments);
            continue;
        }
        if (st != FBF_OK || (st = commit_increment(b, &inc)) != FBF_OK) return st;
        remaining = last ? 0.0 : remaining - h;
        if (inc.estimate <= 0.25 * b->tolerance && 2.0 * h <= h0) h *= 2.0;
        st = report_progress(b, b->now.stats.increments,
                             b->now.stats.increments + (remaining > 0.0 ? (int)ceil(remaining / h) : 0));
        if (st != FBF_OK) return st;
    }
    return FBF_OK;
}

/* The live state's CG guesses are the system's arrays (allocated at its first solve, moved by a
 * hold): bound for a save or a restore, NULL otherwise, so that no stale pointer is left. */
static void bind_guesses(fbf_body *b, int bind)
{
    int k;
    for (k = 0; k < 3; k++) {
        b->now.guess[k] = bind ? b->sys.last_y[k] : NULL;
        b->now.guess[3 + k] = bind ? b->sys.last_z[k] : NULL;
        b->now.guess[6 + k] = bind ? b->sys.Z[k] : NULL;
    }
}

/* The whole step either happens or leaves the body as it was: its state is saved first
 * (src/state.h). */
static fbf_status save(fbf_body *b)
{
    fbf_status st;
    bind_guesses(b, 1);
    b->now.guess_valid = b->sys.last_valid;
    b->now.guess_SZ = b->sys.SZ;
    st = fbf__state_reserve_like(&b->saved, &b->now, &b->allocator);
    if (st == FBF_OK) fbf__state_save(&b->saved, &b->now);
    b->frame.saved = b->frame.live;
    bind_guesses(b, 0);
    if (st != FBF_OK)
        return fbf__body_fail(b, FBF_E_NOMEM, "out of memory for the step's snapshot");
    return FBF_OK;
}

/* Back to the snapshot. The work a step keeps follows two rules: what depends on the factor only
 * (response columns, W's entries) is keyed by the factor's generation and stays; what depends
 * on the state (the contact's H F_old, its last rows and their factor) goes with it. */
static void restore(fbf_body *b)
{
    bind_guesses(b, 1); /* the system's arrays, allocated by now if the step solved */
    fbf__state_restore(&b->now, &b->saved);
    b->frame.live = b->frame.saved; /* a new reference made by the step was the other buffer */
    b->frame.live.renew_fold = 1;   /* the fold order may be of a shape rolled back */
    bind_guesses(b, 0);
    if (b->now.nonlinear) {
        b->sys.last_valid = b->now.guess_valid, b->sys.SZ = b->now.guess_SZ;
        /* Z is back, but under the failed step's matrix generation (a CG update makes one):
         * a new one, so that nothing solved with that matrix passes for this one */
        if (b->sys.generation > 0) b->sys.generation = ++b->sys.last_generation;
    }
    if (b->now.contact_force) { /* its pins go back to the LRU, unevicted: a retry pins them */
        fbf__contact_forget(&b->contact);
        fbf__columns_unpin_all(&b->columns, FBF__PIN_CONTACT);
    }
    if (b->recull) fbf_count_connections(&b->p); /* allocates nothing now: counts of a set that
                                                    passed */
    fbf__body_geometry(b); /* of a shape that passed it before */
}

static const char *step_message(fbf_status st)
{
    switch (st) {
    case FBF_E_SINGULAR:
        return "the system is singular: fix enough vertices (fbf_body_fix) to stop rigid motion";
    case FBF_E_NOMEM: return "out of memory while stepping";
    case FBF_E_NOT_FINITE: return "the solution is not finite";
    case FBF_E_BAD_MESH: return "the deformed shape is degenerate (a zero-area triangle or two "
                                "vertices at one place)";
    case FBF_E_CANCELLED: return "the step was cancelled by the progress callback";
    case FBF_E_INVALID_ARGUMENT: /* after validation, only fiber_young() gives it (assembly.c) */
        return "def.young_law returned a modulus <= 0 for a fiber of the current shape (it must "
               "return a finite value > 0)";
    case FBF_E_DIVERGED: return "the step diverged: take more increments or set a tolerance";
    default: return fbf_status_string(st);
    }
}

/* ---------------------------------------------------------------------------------------------
 * Lean steps (issue 22): a one-increment step whose only load change is one vertex's force, in
 * a body where drag frames are possible, is that frame and nothing else. The ordinary step's
 * O(N) passes (the snapshot, the increment's start copy, B and its copy, the loads' advance,
 * the reactions' sums) would each cost as much as the frame: instead it keeps what the frame
 * changes. The shape: p's axes trade buffers with b->start, so the start stays there unmoved
 * (the fold and move checks read it) and a failure trades back. The loads: one vertex's applied
 * force (b->force_pending says which may differ from its target); the others' increments are
 * +0, which leave the reactions' sums as they are (a sum started at +0 is never -0). A lean
 * step that fails puts back what it changed, bit for bit, and the ordinary step runs instead
 * (and fails or halves as it would have).
 */

typedef struct lean {
    int v;              /* the vertex, 1-based */
    double raw[3];      /* its increment's load as B would hold it (target - applied) */
    double f[3];        /* as the solve takes it (load_of) */
    double volume;      /* the target volume, where the increment ends */
    double pressure0;   /* the pressure at the start */
    int full_check;     /* the fold check took every face */
} lean;

/* The step's loads stay as they are but for forces_pending's force; the acceleration, the
 * density and the fixes as the factor has them. */
static int lean_loads(const fbf_body *b)
{
    const fbf__state *s = &b->now;
    int m;
    return s->forces_set && !s->shifts_set && b->force_pending >= 0 &&
           s->density.applied == s->density.target && s->accel.applied[0] == s->accel.target[0] &&
           s->accel.applied[1] == s->accel.target[1] && s->accel.applied[2] == s->accel.target[2] &&
           b->factored && plan_fixes(b, &m) && m == 0;
}

/* Whether the step can be lean, and its increment in l. */
static int lean_possible(const fbf_body *b, int increments, lean *l)
{
    const double *target, *applied;
    int d;
    if (increments != 1 || b->progress || !fbf__frame_possible(b) || !lean_loads(b) ||
        b->N / COLUMN_SHARE < 1 || b->columns.cap < fbf__columns_block_bytes(b->N))
        return 0; /* by_columns would refuse it (one loaded vertex, a block in the cache) */
    l->v = b->force_pending + 1;
    target = b->now.force.target + 3 * b->force_pending;
    applied = b->now.force.applied + 3 * b->force_pending;
    for (d = 0; d < 3; d++) l->raw[d] = 1.0 * (target[d] - applied[d]); /* gap's, f = 1 */
    l->volume = b->now.volume.target; /* toward(applied, target, 1) */
    l->pressure0 = b->now.pressure;
    l->full_check = 0;
    return load_of(b, l->v, l->raw, l->f);
}

/* p's axes and b->start trade buffers (the live state's shape follows p's). */
static void trade_start(fbf_body *b)
{
    swap(&b->p.X, &b->start[0]);
    swap(&b->p.Y, &b->start[1]);
    swap(&b->p.Z, &b->start[2]);
    b->now.shape[0] = b->p.X, b->now.shape[1] = b->p.Y, b->now.shape[2] = b->p.Z;
}

/* The frame, its start left in b->start (take_frame's, without the solve before it). */
static fbf_status lean_take(fbf_body *b, lean *l)
{
    double moved;
    int far;
    fbf_status st;
    trade_start(b);
    b->frame.saved = b->frame.live; /* a new reference goes to the other buffer */
    b->vol.known = NAN;
    st = fbf__frame_take(b, l->v, l->f, l->volume - b->now.volume.applied, l->volume, &far,
                         &moved);
    if (st == FBF_OK) st = check_runaway(b, far, moved);
    if (st == FBF_OK) st = check_inverted(b, fbf__frame_first_inverted(b, &l->full_check));
    return st;
}

/* Back to the start: what lean_take changed (restore's, for what a frame can change). */
static void lean_undo(fbf_body *b, const lean *l)
{
    trade_start(b);
    b->now.pressure = l->pressure0;
    b->frame.live = b->frame.saved;
    b->frame.live.renew_fold = 1;  /* the fold order may be of the shape rolled back */
    b->frame.stale_geometry = 1;   /* a whole fold check made p's geometry the frame's */
}

/* commit_increment's for the frame: the vertex's reactions and force, the hydrostatic pair
 * where it is (unchanged), the windings, the volume. The loads land on their targets, which
 * their setters checked finite: nothing here can fail. */
static void lean_commit(fbf_body *b, const lean *l)
{
    double *applied = b->now.force.applied + 3 * (l->v - 1);
    int d;
    for (d = 0; d < 3; d++) /* add_linear's at this vertex: the other fixed axes' loads are +0 */
        if (b->p.Fixed[l->v + d * b->N] == 1) b->now.reaction_loads[3 * (l->v - 1) + d] += l->raw[d];
    b->now.reaction_moved = 1;
    memcpy(applied, b->now.force.target + 3 * (l->v - 1), 3 * sizeof *applied);
    memcpy(b->now.accel.applied, b->now.accel.target, sizeof b->now.accel.applied);
    b->now.density.applied = b->now.density.target;
    fbf__frame_commit_windings(b, l->full_check);
    b->now.volume.applied = l->volume;
    b->now.stats.increments++;
    b->force_pending = FBF__FORCES_SETTLED;
}

/* The step as a lean frame when it can be one: 1 when taken (it cannot fail once its frame
 * passed), 0 when the ordinary step is to run (the body as it was). */
static int lean_step(fbf_body *b, int increments)
{
    const double t0 = fbf__seconds();
    lean l;
    if (!lean_possible(b, increments, &l)) return 0;
    if (lean_take(b, &l) != FBF_OK) {
        lean_undo(b, &l);
        memset(&b->now.stats, 0, sizeof b->now.stats);
        return 0;
    }
    lean_commit(b, &l);
    b->timings.solve += fbf__seconds() - t0;
    return 1;
}

/* The step from its snapshot (save): all of it happens, or the body is back as it was. */
static fbf_status ordinary_step(fbf_body *b, int increments)
{
    fbf_status st;
    begin_transaction(b);
    b->error[0] = '\0'; /* the place that fails may say what failed */
    st = prepare_factor(b, 0);
    if (st == FBF_OK)
        st = b->tolerance > 0.0 ? adaptive_increments(b, increments)
                                : fixed_increments(b, increments);
    end_transaction(b, st); /* the factor in hand goes back with the state */
    if (st != FBF_OK) {
        restore(b);
        if (!b->error[0]) fbf__message(b->error, sizeof b->error, "%s", step_message(st));
    } else {
        b->error[0] = '\0';
        b->force_pending = FBF__FORCES_SETTLED; /* the last increment lands on the targets */
    }
    return st;
}

static fbf_status step(fbf_body *b, int increments);

fbf_status fbf_body_step(fbf_body *b, int increments)
{
    fbf_status st;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_step");
    b->busy = 1; /* the progress callback, support functions and the strain law run in it */
    st = step(b, increments);
    b->busy = 0;
    return st;
}

static fbf_status step(fbf_body *b, int increments)
{
    fbf_status st = FBF_OK;
    if (increments < 1 || increments > b->max_increments) {
        fbf__message(b->error, sizeof b->error, "increments = %d: must be in 1 .. %d "
                     "(fbf_body_def.max_increments)", increments, b->max_increments);
        return FBF_E_INVALID_ARGUMENT;
    }
    memset(&b->timings, 0, sizeof b->timings);
    memset(&b->now.stats, 0, sizeof b->now.stats);
    b->sys.krylov_iterations = 0;
    if ((st = check_held(b)) != FBF_OK) return st;
    if (lean_step(b, increments)) b->error[0] = '\0';
    else if ((st = save(b)) != FBF_OK) return st;
    else st = ordinary_step(b, increments);
    { /* the last increment's volume Newton knows V (one pass over the faces less) */
        const double V = st == FBF_OK && b->volume == FBF_VOLUME_EXACT &&
                                 fbf__is_finite(b->vol.known)
                             ? b->vol.known
                             : fbf__paper_volume(&b->p);
        b->now.stats.volume_error = (V - b->now.volume.applied) / b->now.volume.applied;
    }
    b->now.stats.krylov_iterations = (int)b->sys.krylov_iterations;
    return st;
}

static fbf_status refactor(fbf_body *b);

fbf_status fbf_body_refactor(fbf_body *b)
{
    fbf_status st;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_refactor");
    b->busy = 1; /* the strain law runs in it */
    st = refactor(b);
    b->busy = 0;
    return st;
}

static fbf_status refactor(fbf_body *b)
{
    fbf_step_stats stats;
    fbf_status st;
    stats = b->now.stats;
    if ((st = check_held(b)) != FBF_OK) return st;
    begin_transaction(b);
    if (b->mode == FBF_MODE_LINEAR)
        st = prepare_factor(b, 1);
    else
        st = factor(b); /* of the current shape (p's geometry is always of it) */
    end_transaction(b, st);
    b->now.stats = stats;   /* the stats stay those of the last step */
    if (st != FBF_OK) return fbf__body_fail(b, st, "refactoring: %s", step_message(st));
    b->error[0] = '\0';
    return FBF_OK;
}
