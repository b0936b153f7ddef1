/* The host API's setters (0-based): fixes and forces one vertex at a time or in batches (a batch
 * is checked whole before anything changes), and the material constants between steps (since
 * 0.4.0; fiberfluid.h says what each costs). */
#include "body.h"

#include "common.h"
#include "reactions.h"

#include <stddef.h>
#include <string.h>

/* "entry k: " for entry k of a batch, "" for a single call (entry < 0): messages name it. */
static void entry_text(char *buf, size_t size, int entry)
{
    if (entry < 0) buf[0] = '\0';
    else fbf__message(buf, size, "entry %d: ", entry);
}

/* A batch of count entries: count >= 0, and its arrays given when count > 0 (values NULL and
 * name NULL: the batch has vertices only). */
static fbf_status check_batch(fbf_body *b, int count, const int *vertices, const double *values,
                              const char *name)
{
    if (count < 0)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "count = %d: must be >= 0", count);
    if (count > 0 && !vertices)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "vertices is NULL (count %d)", count);
    if (count > 0 && name && !values)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "%s is NULL (count %d)", name, count);
    return FBF_OK;
}

/* The vertex of an entry (entry < 0: of a single call) is one of the body's. */
static fbf_status check_vertex(fbf_body *b, int entry, int vertex)
{
    char at[32];
    if (fbf__body_vertex_ok(b, vertex)) return FBF_OK;
    entry_text(at, sizeof at, entry);
    return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "%svertex %d is out of range (0..%d)", at,
                          vertex, b->N - 1);
}

/* ---------------------------------------------------------------------------------------------
 * Fixes.
 */

/* Axis d of vertex v changes between fixed and free. Prescribed displacements count from the rest
 * position and move in increments from what was applied: a newly fixed axis holds the vertex where
 * it is now (applied = target = its displacement), a freed axis drops its prescription. */
static void hold_where_it_is(fbf_body *b, int v, int d, int fixing)
{
    const double *now = d == 0 ? b->p.X : d == 1 ? b->p.Y : b->p.Z;
    const double u = fixing ? now[v + 1] - b->rest[d][v + 1] : 0.0;
    b->now.shift.applied[3 * v + d] = b->now.shift.target[3 * v + d] = u;
    if (u != 0.0) b->now.shifts_set = 1;
}

/* Fixing `axes` of vertex v changes which of its axes the host fixes (the reactions fold). */
static int fix_changes(const fbf_body *b, int v, unsigned axes)
{
    int d;
    for (d = 0; d < 3; d++)
        if ((b->p.Fixed[v + 1 + d * b->N] == 1) != (int)((axes >> d) & 1u)) return 1;
    return 0;
}

/* fbf_body_fix of a checked vertex, the reactions folded. */
static void apply_fix(fbf_body *b, int vertex, unsigned axes)
{
    int d;
    for (d = 0; d < 3; d++) {
        int *fixed = &b->p.Fixed[vertex + 1 + d * b->N];
        const int want = (axes >> d) & 1u;
        /* the next step compares the fixes with its factor's: a new one becomes a constraint
         * on that factor, other changes refactor (src/constraints.c) */
        if ((*fixed == 1) != want) hold_where_it_is(b, vertex, d, want);
        if (want && b->pin[d]) { /* a host's fix holds the axis now: the pin goes */
            b->p.Fixed[b->pin[d] + d * b->N] = 0;
            b->pin[d] = 0;
            b->factored = 0;
        }
        if (*fixed != FBF__PIN || want) *fixed = want;
    }
}

fbf_status fbf__body_refuse_grabbed(fbf_body *b, int v, int entry, const char *call)
{
    char at[32];
    if (!b->now.grab_of || b->now.grab_of[v] < 0) return FBF_OK;
    entry_text(at, sizeof at, entry);
    return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "%s%s: vertex %d is held by grab %d "
                          "(fbf_body_move_grab moves it; fbf_body_release_grab frees it)", at,
                          call, v, b->now.grab_of[v]);
}

/* fbf_body_fix on vertices[0..count-1] (a checked batch; batch: the messages name the entry):
 * the vertices and the axes checked first, the changing axes' reactions restarted, then each
 * vertex in order. */
fbf_status fbf__body_fix_vertices(fbf_body *b, int count, const int *vertices, unsigned axes,
                                  int batch, int by_grab)
{
    int i, changes = 0;
    fbf_status st;
    for (i = 0; i < count; i++)
        if ((st = check_vertex(b, batch ? i : -1, vertices[i])) != FBF_OK ||
            (!by_grab && (st = fbf__body_refuse_grabbed(b, vertices[i], batch ? i : -1,
                                                        "fix")) != FBF_OK))
            return st;
    if (axes & ~FBF_AXIS_ALL)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "unknown axis bits %u (FBF_AXIS_ALL is "
                              "7)", axes);
    for (i = 0; i < count && !changes; i++) changes = fix_changes(b, vertices[i], axes);
    if (changes && (st = fbf__reactions_restart(fbf__body_ctx(b), count, vertices, axes)) != FBF_OK)
        return fbf__body_fail(b, st, "%s while keeping the reactions", fbf_status_string(st));
    for (i = 0; i < count; i++) apply_fix(b, vertices[i], axes);
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_fix(fbf_body *b, int vertex, unsigned axes)
{
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_fix");
    return fbf__body_fix_vertices(b, 1, &vertex, axes, 0, 0);
}

fbf_status fbf_body_fix_many(fbf_body *b, int count, const int *vertices, unsigned axes)
{
    fbf_status st;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_fix_many");
    if ((st = check_batch(b, count, vertices, NULL, NULL)) != FBF_OK) return st;
    return fbf__body_fix_vertices(b, count, vertices, axes, 1, 0);
}

int fbf_body_is_fixed(const fbf_body *b, int vertex)
{
    int d, axes = 0;
    if (!b || !fbf__body_vertex_ok(b, vertex)) return 0;
    for (d = 0; d < 3; d++) /* 1: the host's; FBF__PIN: the step's, for an axis tools hold */
        if (b->p.Fixed[vertex + 1 + d * b->N] == 1) axes |= 1 << d;
    return axes;
}

/* ---------------------------------------------------------------------------------------------
 * Forces.
 */

/* The force f (NULL: missing) of an entry (entry < 0: of a single call) can be a target. */
static fbf_status check_force(fbf_body *b, int entry, int vertex, const double *f)
{
    char at[32];
    int k = -1;
    fbf_status st = check_vertex(b, entry, vertex);
    if (st != FBF_OK) return st;
    if (f && (k = fbf__non_finite_component(f)) < 0) return FBF_OK;
    entry_text(at, sizeof at, entry);
    if (!f)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "%sforce is NULL for vertex %d", at,
                              vertex);
    return fbf__body_fail(b, FBF_E_NOT_FINITE, "%sforce on vertex %d: %c = %g is not finite", at,
                          vertex, "xyz"[k], f[k]);
}

static void store_force(fbf_body *b, int vertex, const double f[3])
{
    memcpy(b->now.force.target + 3 * vertex, f, 3 * sizeof *f);
    if (f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0) b->now.forces_set = 1;
    /* one vertex pending keeps a drag frame lean (body_step.c); a second, any */
    b->force_pending = b->force_pending == FBF__FORCES_SETTLED || b->force_pending == vertex
                           ? vertex
                           : FBF__FORCES_ANY;
}

fbf_status fbf_body_set_force(fbf_body *b, int vertex, const double f[3])
{
    fbf_status st;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_set_force");
    if ((st = check_force(b, -1, vertex, f)) != FBF_OK) return st;
    store_force(b, vertex, f);
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_set_forces(fbf_body *b, int count, const int *vertices, const double *forces)
{
    fbf_status st;
    int i;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_set_forces");
    if ((st = check_batch(b, count, vertices, forces, "forces")) != FBF_OK) return st;
    for (i = 0; i < count; i++)
        if ((st = check_force(b, i, vertices[i], forces + 3 * (size_t)i)) != FBF_OK) return st;
    for (i = 0; i < count; i++) store_force(b, vertices[i], forces + 3 * (size_t)i);
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_clear_forces(fbf_body *b)
{
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_clear_forces");
    /* forces_set stays: the applied forces go to 0 over the next step */
    memset(b->now.force.target, 0, 3 * (size_t)b->N * sizeof *b->now.force.target);
    b->force_pending = FBF__FORCES_ANY;
    b->error[0] = '\0';
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * Material (since 0.4.0). The step is incremental: what it has done stays, and the new constants
 * act on the load changes of the next steps.
 */

/* A constant that must be finite and >= 0 (surface tension, density). */
static fbf_status check_non_negative(fbf_body *b, const char *name, double value)
{
    if (!fbf__is_finite(value))
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "%s = %g is not finite", name, value);
    if (!(value >= 0.0))
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "%s = %g: must be >= 0", name, value);
    return FBF_OK;
}

/* Before the stiffness changes. Linear mode's reactions since the last fold are taken lazily with
 * the factored (rest) matrix, which reads the constants: they are folded first, as before a fix;
 * and the rest matrix is factored again at the next step. Nonlinear mode builds every
 * increment's matrix from the constants anyway (and sums its reactions as it goes). */
static fbf_status stiffness_changes(fbf_body *b)
{
    fbf_status st = fbf__reactions_fold(fbf__body_ctx(b));
    if (st != FBF_OK)
        return fbf__body_fail(b, st, "%s while keeping the reactions", fbf_status_string(st));
    if (b->mode == FBF_MODE_LINEAR) b->factored = 0;
    return FBF_OK;
}

fbf_status fbf_body_set_young(fbf_body *b, const double young[3])
{
    fbf_status st;
    int k;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_set_young");
    if (b->model->elastic_K)
        return fbf__body_fail(b, FBF_E_UNSUPPORTED, "set_young: young is the fiber model's; an "
                              "elastic body's modulus is its def's elastic_modulus (its "
                              "stiffness is made at create)");
    if (!young) return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "young is NULL");
    if ((k = fbf__non_finite_component(young)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "young[%d] = %g is not finite", k, young[k]);
    for (k = 0; k < 3; k++)
        if (!(young[k] > 0.0))
            return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "young[%d] = %g: must be > 0", k,
                                  young[k]);
    if ((young[0] != b->p.Yx || young[1] != b->p.Yy || young[2] != b->p.Yz) &&
        (st = stiffness_changes(b)) != FBF_OK)
        return st;
    b->p.Yx = young[0];
    b->p.Yy = young[1];
    b->p.Yz = young[2];
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_set_surface_tension(fbf_body *b, double gamma)
{
    fbf_status st;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_set_surface_tension");
    if ((st = check_non_negative(b, "surface_tension", gamma)) != FBF_OK) return st;
    if (gamma != b->p.gamma && (st = stiffness_changes(b)) != FBF_OK) return st;
    b->p.gamma = gamma;
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_set_density(fbf_body *b, double density)
{
    fbf_status st;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_set_density");
    if ((st = check_non_negative(b, "density", density)) != FBF_OK) return st;
    b->now.density.target = density; /* the target: the applied density moves to it over the
                                        next step */
    b->error[0] = '\0';
    return FBF_OK;
}
