/* fbf_body_step: loads applied in increments (NOTES.md, "Loading in steps"), each solved with the
 * paper's routines. Linear mode factors the rest-shape matrix once; nonlinear mode rebuilds and
 * refactors it from the current shape every increment. A failure rolls the body back. */
#include "body.h"

#include "assembly.h"
#include "common.h"
#include "cull.h"
#include "timer.h"

#include <string.h>

static void swap(double **a, double **b)
{
    double *t = *a;
    *a = *b;
    *b = t;
}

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
 * vertex (NOTES.md, "Structure worth knowing"). Returns the first free axis, or -1. */
static int unfixed_axis(const fbf_body *b)
{
    int d, i;
    for (d = 0; d < 3; d++) {
        for (i = 1; i <= b->N && !b->p.Fixed[i + d * b->N]; i++) continue;
        if (i > b->N) return d;
    }
    return -1;
}

static fbf_status factor_rest_shape(fbf_body *b)
{
    fbf_status st;
    swap_rest(b);
    st = fbf__body_geometry(b);
    if (st == FBF_OK) st = fbf__system_factor(&b->sys, &b->timings);
    swap_rest(b);
    if (st == FBF_OK) st = fbf__body_geometry(b); /* back to the current shape's S_i */
    if (st == FBF_OK) b->factored = 1;
    return st;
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

/* applied[k] += f (target[k] - applied[k]) for k < n. */
static void move_toward(double *restrict applied, const double *restrict target, double f,
                        size_t n)
{
    size_t k;
    for (k = 0; k < n; k++) applied[k] += f * (target[k] - applied[k]);
}

static void increment_rhs(fbf_body *b, double f, double accel_new[3])
{
    fbf_paper *p = &b->p;
    const int N = b->N;
    double *force[3] = {p->ForceX, p->ForceY, p->ForceZ};
    int d;
    for (d = 0; d < 3 && b->forces_set; d++)
        gap(force[d] + 1, b->target_force + d, b->applied_force + d, f, N);
    p->gd = 0.0;
    fbf_vector_B(p); /* forces only: cannot fail on finite targets */
    for (d = 0; d < 3; d++)
        accel_new[d] = b->applied_accel[d] + f * (b->target_accel[d] - b->applied_accel[d]);
    fbf__add_pressure_load(p, accel_new, b->applied_accel, b->density, p->B);
}

/* delta[i + dN] = the increment of the prescribed displacement of vertex i, axis d. */
static void shift_increment(fbf_body *b, double f)
{
    int d;
    for (d = 0; d < 3 && b->shifts_set; d++)
        gap(b->delta + 1 + d * b->N, b->target_shift + d, b->applied_shift + d, f, b->N);
}

static void advance_loads(fbf_body *b, double f, const double accel_new[3])
{
    if (b->forces_set) move_toward(b->applied_force, b->target_force, f, 3 * (size_t)b->N);
    if (b->shifts_set) move_toward(b->applied_shift, b->target_shift, f, 3 * (size_t)b->N);
    memcpy(b->applied_accel, accel_new, sizeof b->applied_accel);
}

/* The first of n doubles that is not finite, or -1. */
static long first_non_finite(const double *x, size_t n)
{
    size_t k;
    for (k = 0; k < n; k++)
        if (!fbf__is_finite(x[k])) return (long)k;
    return -1;
}

/* After an increment: the sums it added to (pressure, positions, applied loads) are finite, or
 * FBF_E_NOT_FINITE with a message naming the first that is not (each increment's solution is
 * finite; its sum with what came before may still overflow). */
static fbf_status check_accumulated(fbf_body *b)
{
    const double *axes[3] = {b->p.X + 1, b->p.Y + 1, b->p.Z + 1};
    const size_t N = (size_t)b->N;
    long k;
    int d;
    if (!fbf__is_finite(b->pressure))
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "the accumulated pressure is %g",
                              b->pressure);
    for (d = 0; d < 3; d++)
        if ((k = first_non_finite(axes[d], N)) >= 0)
            return fbf__body_fail(b, FBF_E_NOT_FINITE, "vertex %ld's %c position is %g", k,
                                  "xyz"[d], axes[d][k]);
    if ((k = first_non_finite(b->applied_accel, 3)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "the applied acceleration's %c is %g",
                              "xyz"[k], b->applied_accel[k]);
    if (b->forces_set && (k = first_non_finite(b->applied_force, 3 * N)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "the applied force on vertex %ld is not "
                              "finite", k / 3);
    if (b->shifts_set && (k = first_non_finite(b->applied_shift, 3 * N)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "the prescribed displacement of vertex "
                              "%ld is not finite", k / 3);
    return FBF_OK;
}

static fbf_status solve_increment(fbf_body *b, double f)
{
    fbf_paper *p = &b->p;
    double accel_new[3], t0;
    fbf_status st;
    int i;
    if (b->recull && (st = fbf__body_cull(b, b->error, sizeof b->error)) != FBF_OK)
        return st; /* folds drop fibers */
    if (b->mode == FBF_MODE_NONLINEAR && (st = fbf__system_factor(&b->sys, &b->timings)) != FBF_OK)
        return st;
    t0 = fbf__seconds();
    increment_rhs(b, f, accel_new);
    b->timings.assembly += fbf__seconds() - t0;
    t0 = fbf__seconds();
    shift_increment(b, f);
    st = fbf__system_solve(&b->sys, p->B, b->shifts_set ? b->delta : NULL);
    for (i = 1; st == FBF_OK && i <= p->n; i++)
        if (!fbf__is_finite(p->B[i])) st = FBF_E_NOT_FINITE;
    if (st == FBF_OK) {
        for (i = 1; i <= b->N; i++) {
            p->X[i] += p->B[i];
            p->Y[i] += p->B[i + b->N];
            p->Z[i] += p->B[i + 2 * b->N];
        }
        b->pressure += p->B[p->n];
        advance_loads(b, f, accel_new);
        st = check_accumulated(b);
        if (st == FBF_OK) st = fbf__body_geometry(b); /* S_i, h_i of the new shape */
    }
    b->timings.solve += fbf__seconds() - t0;
    return st;
}

/* The whole step either happens or leaves the body as it was: what it changes is saved first. */
typedef struct saved_state {
    double accel[3];
    double pressure;
} saved_state;

static double *axis(fbf_body *b, int d) { return d == 0 ? b->p.X : d == 1 ? b->p.Y : b->p.Z; }

static void save(fbf_body *b, saved_state *s)
{
    const size_t n3 = 3 * (size_t)b->N * sizeof(double);
    int d;
    for (d = 0; d < 3; d++) memcpy(b->backup[d], axis(b, d), ((size_t)b->N + 1) * sizeof(double));
    memcpy(b->backup_force, b->applied_force, n3);
    memcpy(b->backup_shift, b->applied_shift, n3);
    memcpy(s->accel, b->applied_accel, sizeof s->accel);
    s->pressure = b->pressure;
    if (b->recull) {
        memcpy(b->backup_kept, b->kept, fbf__cull_bitset_bytes(b->N));
        b->backup_pairs = b->kept_pairs;
    }
}

static void restore(fbf_body *b, const saved_state *s)
{
    const size_t n3 = 3 * (size_t)b->N * sizeof(double);
    int d;
    for (d = 0; d < 3; d++) memcpy(axis(b, d), b->backup[d], ((size_t)b->N + 1) * sizeof(double));
    memcpy(b->applied_force, b->backup_force, n3);
    memcpy(b->applied_shift, b->backup_shift, n3);
    memcpy(b->applied_accel, s->accel, sizeof s->accel);
    b->pressure = s->pressure;
    if (b->recull) {
        memcpy(b->kept, b->backup_kept, fbf__cull_bitset_bytes(b->N));
        b->kept_pairs = b->backup_pairs;
        fbf_count_connections(&b->p); /* allocates nothing now: counts of a set that passed */
    }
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
    default: return fbf_status_string(st);
    }
}

fbf_status fbf_body_step(fbf_body *b, int increments)
{
    saved_state saved;
    fbf_status st = FBF_OK;
    int k;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    if (increments < 1 || increments > b->max_increments) {
        fbf__message(b->error, sizeof b->error, "increments = %d: must be in 1 .. %d "
                     "(fbf_body_def.max_increments)", increments, b->max_increments);
        return FBF_E_INVALID_ARGUMENT;
    }
    memset(&b->timings, 0, sizeof b->timings);
    if (unfixed_axis(b) >= 0) {
        fbf__message(b->error, sizeof b->error, "the system is singular: no vertex is fixed in %c;"
                     " fix at least one per axis (fbf_body_fix) to stop rigid motion",
                     "xyz"[unfixed_axis(b)]);
        return FBF_E_SINGULAR;
    }
    save(b, &saved);
    b->error[0] = '\0'; /* the place that fails may say what failed */
    if (b->mode == FBF_MODE_LINEAR && !b->factored) st = factor_rest_shape(b);
    /* Increment k takes 1/(increments - k) of what remains: equal steps, exact at the end. */
    for (k = 0; st == FBF_OK && k < increments; k++) {
        st = solve_increment(b, 1.0 / (increments - k));
        if (st == FBF_OK && b->progress && b->progress(k + 1, increments, b->progress_user)) {
            fbf__message(b->error, sizeof b->error, "cancelled by the progress callback after "
                         "increment %d of %d", k + 1, increments);
            st = FBF_E_CANCELLED;
        }
    }
    if (st != FBF_OK) {
        /* Linear mode's factors stay valid: a failed factorization never set factored, and the
         * increments only read them. */
        restore(b, &saved);
        if (!b->error[0]) fbf__message(b->error, sizeof b->error, "%s", step_message(st));
        return st;
    }
    b->error[0] = '\0';
    return FBF_OK;
}
