/* Haptics (fiberfluid.h, "Haptics"; docs/contact.md, "Haptic ticks"): the two-rate scheme. A
 * sync (the simulation thread) steps the body and builds the contact model of its state; a tick
 * (the device's thread) solves the contact problem of that model at the device's pose.
 *
 * The model of a sync, for the k candidate rows c (vertex v_c at y_c, tool normal n_c, the step's
 * force lambda0_c >= 0 along it): the body's motion under extra row forces is H C^T (lambda -
 * lambda0) (H: the response of the paper's system with the volume row held, src/columns.h), so
 * with W = C H C^T the gap of row c at a tick is
 *   g_c = phi_c(pose) + (W (lambda - lambda0))_c,
 * phi_c(pose) the signed distance of y_c to the row's tangent plane of the tool at the sync,
 * carried with the tool's rigid motion to the tick's pose. The tick solves
 *   g = q + W lambda >= 0, lambda >= 0, lambda . g = 0,   q = phi(pose) - W lambda0
 * exactly by an active set whose block W_AA keeps its Cholesky factor by row updates (O(m^2) a
 * change), starting from the last tick's set: a tick that changes nothing costs two triangular
 * solves and one product with the inactive rows.
 *
 * Threads: the models live in three slots handed over by a triple buffer (one atomic exchange of
 * an index publishes or takes one, so the ticks never wait and never read a slot being
 * written); the device's poses reach the sync by a second, small triple buffer. */
#include "body.h"

#include "common.h"
#include "contact.h"
#include "tool.h"

#include <math.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * One atomic index (a triple buffer's middle slot, with FRESH: it holds news).
 */

#if defined(__GNUC__) || defined(__clang__)
#define FBF__HAVE_ATOMICS 1
static long exchange_index(long *slot, long value)
{
    return __atomic_exchange_n(slot, value, __ATOMIC_ACQ_REL);
}
static long load_index(long *slot) { return __atomic_load_n(slot, __ATOMIC_ACQUIRE); }
#elif defined(_MSC_VER)
#include <intrin.h>
#define FBF__HAVE_ATOMICS 1
static long exchange_index(long *slot, long value)
{
    return _InterlockedExchange((volatile long *)slot, value);
}
static long load_index(long *slot)
{
    return _InterlockedCompareExchange((volatile long *)slot, 0, 0);
}
#else
#define FBF__HAVE_ATOMICS 0 /* fbf_body_haptic_begin says FBF_E_UNSUPPORTED */
static long exchange_index(long *slot, long value)
{
    const long old = *slot;
    *slot = value;
    return old;
}
static long load_index(long *slot) { return *slot; }
#endif

enum { FRESH = 4, SLOT_MASK = 3 };

/* A triple buffer's indices: the writer's slot, the reader's, the one in between. */
typedef struct handoff {
    int writer, reader;
    long middle;
} handoff;

static void handoff_init(handoff *t)
{
    t->writer = 0, t->reader = 1, t->middle = 2;
}

/* The writer's slot goes to the middle, marked fresh; it takes the middle's. */
static void handoff_publish(handoff *t)
{
    t->writer = (int)(exchange_index(&t->middle, t->writer | FRESH) & SLOT_MASK);
}

/* The reader takes the middle's slot if it is fresh; 1 when it did. */
static int handoff_take(handoff *t)
{
    if (!(load_index(&t->middle) & FRESH)) return 0;
    t->reader = (int)(exchange_index(&t->middle, t->reader) & SLOT_MASK);
    return 1;
}

/* ---------------------------------------------------------------------------------------------
 * The model of a sync (one slot).
 */

typedef struct model {
    int k, capacity;  /* candidate rows, and the room of the arrays below */
    long number;      /* 1 for begin's, +1 per sync */
    double pos[3], rot[4], extent;
    fbf__tool tool;   /* the tool's shape, posed by the ticks (closed forms only, see gaps_at) */
    int *vertex;      /* [k] 1-based */
    double *y;        /* [3k] the vertex's position at the sync */
    double *plane;    /* [6k] the tangent plane in the tool's frame: a point, the normal */
    double *normal;   /* [3k] the row's direction (the tool's normal at the sync) */
    double *lambda0;  /* [k] the step's force along the row */
    double *r0;       /* [k] W lambda0 + touch */
    double *touch;    /* [k] a pushed row's gap at the sync (0 to the step's tolerance) */
    double *wmax;     /* [k] max_j |W_cj|: bounds what the pushes can move row c */
    /* The ticks' record of each inactive row (the reader's): its gap, q and the pushes' drift
     * when it was last measured (maybe_inside); seen_drift -inf: measure it. */
    double *seen_gap, *seen_q, *seen_drift, *last_lambda, drift;
    int *moved;       /* [k] scratch: the rows whose force changed since the sync */
    double *W;        /* [k capacity]: W[c capacity + j] = n_c . (H n_j e_j) at v_c */
    double *V;        /* [3k capacity]: V[(3c + d) capacity + j] = (H n_j e_j) at v_c along d */
    /* The tick's (the reader's) state, starting at the sync's active set: */
    double *L;        /* [capacity^2] Cholesky factor of W_AA, rows in the order of idx */
    int *idx, m;      /* the active rows */
    int *at;          /* [k] the row's place in idx, -1: inactive */
    int *stuck;       /* [k] the row could not join (W_AA semidefinite with it) */
    double *q, *lambda, *z, *x; /* [k] scratch */
    double *tick_normal; /* [3k] the tool's normal at y_c at the tick's pose */
} model;

struct fbf_haptic {
    fbf_allocator allocator;
    fbf_body *body;
    int tool;
    model slot[3];
    handoff models;
    /* The device's last pose (written by the ticks, read by the sync). */
    struct pose {
        double pos[3], rot[4];
        int has_rot;
    } pose[3];
    handoff poses;
    int pose_seen;          /* the sync has taken a pose */
    double last_pos[3];     /* the tool's position at the last sync (its travel since) */
    long syncs;
    /* The ticks' blending of a new model (the reader's): the force of the last tick less the new
     * model's at the first tick on it, added in a share that falls linearly to 0. */
    double last_force[3], last_torque[3], offset[3], offset_torque[3];
    int have_last, last_had_torque, blend_ticks, blend_left, ticks_on_model;
    fbf_haptic_info info;   /* of the last tick */
    char error[FBF_ERROR_SIZE];
};

/* The model's arrays, the one list of them (model_free and model_reserve walk it): each with its
 * length per row, or per row squared (a k x k matrix) when `square`. */
enum { INT_ARRAYS = 5, DOUBLE_ARRAYS = 19 };
typedef struct arrays {
    int **ints[INT_ARRAYS];
    double **doubles[DOUBLE_ARRAYS];
    int per[DOUBLE_ARRAYS], square[DOUBLE_ARRAYS];
} arrays;

static arrays arrays_of(model *M)
{
    arrays r;
    double **d[DOUBLE_ARRAYS];
    static const int per[DOUBLE_ARRAYS] = {3, 6, 3, 1, 1, 1, 1, 1, 1, 1, 3, 1, 1, 1, 1, 1,
                                           1, 3, 1};
    static const int square[DOUBLE_ARRAYS] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                              1, 1, 1};
    int i;
    r.ints[0] = &M->vertex, r.ints[1] = &M->idx, r.ints[2] = &M->at, r.ints[3] = &M->stuck;
    r.ints[4] = &M->moved;
    d[0] = &M->y, d[1] = &M->plane, d[2] = &M->normal, d[3] = &M->lambda0, d[4] = &M->r0;
    d[5] = &M->touch, d[6] = &M->q, d[7] = &M->lambda, d[8] = &M->z, d[9] = &M->x;
    d[10] = &M->tick_normal, d[11] = &M->wmax, d[12] = &M->seen_gap, d[13] = &M->seen_q;
    d[14] = &M->seen_drift, d[15] = &M->last_lambda, d[16] = &M->W, d[17] = &M->V;
    d[18] = &M->L;
    for (i = 0; i < DOUBLE_ARRAYS; i++)
        r.doubles[i] = d[i], r.per[i] = per[i], r.square[i] = square[i];
    return r;
}

static void model_free(model *M, const fbf_allocator *a)
{
    const arrays r = arrays_of(M);
    int i;
    for (i = 0; i < INT_ARRAYS; i++) fbf__free(a, *r.ints[i]);
    for (i = 0; i < DOUBLE_ARRAYS; i++) fbf__free(a, *r.doubles[i]);
    memset(M, 0, sizeof *M);
}

/* Room for k rows (the writer's slot only: the reader never sees it while it grows). */
static fbf_status model_reserve(model *M, const fbf_allocator *a, int k)
{
    arrays r;
    size_t c;
    long number = M->number;
    int i, ok = 1;
    if (k <= M->capacity) return FBF_OK;
    model_free(M, a);
    M->number = number;
    k = k < 16 ? 16 : k + k / 2; /* growth: a few more rows do not reallocate */
    c = (size_t)k;
    r = arrays_of(M);
    for (i = 0; i < INT_ARRAYS; i++) ok &= (*r.ints[i] = fbf__calloc(a, c, sizeof(int))) != NULL;
    for (i = 0; i < DOUBLE_ARRAYS; i++) {
        const size_t len = (size_t)r.per[i] * c * (r.square[i] ? c : 1);
        ok &= (*r.doubles[i] = fbf__calloc(a, len, sizeof(double))) != NULL;
    }
    if (!ok) {
        model_free(M, a);
        M->number = number;
        return FBF_E_NOMEM;
    }
    M->capacity = k;
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * The active block's Cholesky factor, kept by rows (the tick's).
 */

/* The contact's pivot floor (src/contact.c): a row whose pivot is below it relative to its
 * diagonal would make W_AA semidefinite. */
#define FBF__HAPTIC_PIVOT 1e-12

/* Row j joins at the end of the active set: L gains the row (L^-1 W_Aj, sqrt(W_jj - |.|^2)).
 * 0 when that pivot is not positive (the row is left out). */
static int factor_append(model *M, int j)
{
    const size_t ld = (size_t)M->capacity;
    double *row = M->L + (size_t)M->m * ld, d = M->W[j * ld + j];
    const double wjj = d;
    int a;
    for (a = 0; a < M->m; a++) {
        const double *La = M->L + (size_t)a * ld;
        row[a] = (M->W[(size_t)M->idx[a] * ld + j] - fbf__dot(La, row, 0, a)) / La[a];
        d -= row[a] * row[a];
    }
    if (!(d > FBF__HAPTIC_PIVOT * wjj)) return 0;
    row[M->m] = sqrt(d);
    M->idx[M->m] = j;
    M->at[j] = M->m++;
    return 1;
}

/* L L^T += x x^T on the trailing block from (p, p), x of length n (Givens rotations). */
static void factor_update(model *M, int p, int n, double *x)
{
    const size_t ld = (size_t)M->capacity;
    int r, i;
    for (r = 0; r < n; r++) {
        double *Lrr = M->L + (size_t)(p + r) * ld + (size_t)(p + r);
        const double h = hypot(*Lrr, x[r]), c = h / *Lrr, s = x[r] / *Lrr;
        *Lrr = h;
        for (i = r + 1; i < n; i++) {
            double *Lir = M->L + (size_t)(p + i) * ld + (size_t)(p + r);
            *Lir = (*Lir + s * x[i]) / c;
            x[i] = c * x[i] - s * *Lir;
        }
    }
}

/* The active row at place p leaves: its row and column go, and the rows below take its column
 * into their block (a rank-one update). */
static void factor_remove(model *M, int p)
{
    const size_t ld = (size_t)M->capacity;
    int i;
    M->at[M->idx[p]] = -1;
    for (i = p + 1; i < M->m; i++) {
        const double *from = M->L + (size_t)i * ld;
        double *to = M->L + (size_t)(i - 1) * ld;
        M->x[i - p - 1] = from[p];
        memmove(to, from, (size_t)p * sizeof *to);
        memmove(to + p, from + p + 1, (size_t)(i - p) * sizeof *to);
        M->idx[i - 1] = M->idx[i];
        M->at[M->idx[i - 1]] = i - 1;
    }
    M->m--;
    factor_update(M, p, M->m - p, M->x);
}

/* lambda_A = W_AA^-1 (-q_A), lambda = 0 elsewhere. */
static void solve_active(model *M)
{
    const size_t ld = (size_t)M->capacity;
    int a, b;
    for (a = 0; a < M->k; a++) M->lambda[a] = 0.0;
    for (a = 0; a < M->m; a++) { /* L z = -q_A */
        const double *La = M->L + (size_t)a * ld;
        M->z[a] = (-M->q[M->idx[a]] - fbf__dot(La, M->z, 0, a)) / La[a];
    }
    for (b = M->m - 1; b >= 0; b--) { /* L^T x = z, by the rows of L */
        const double *Lb = M->L + (size_t)b * ld;
        const double xb = M->z[b] / Lb[b];
        for (a = 0; a < b; a++) M->z[a] -= Lb[a] * xb;
        M->lambda[M->idx[b]] = xb;
    }
}

/* The gap of inactive row i at the solution. */
static double gap_of(const model *M, int i)
{
    const double *Wi = M->W + (size_t)i * (size_t)M->capacity;
    double g = M->q[i];
    int a;
    for (a = 0; a < M->m; a++) g += Wi[M->idx[a]] * M->lambda[M->idx[a]];
    return g;
}

/* drift += |lambda - the last solve's lambda|_1: the pushes' change since a model's first tick,
 * which bounds how far they can have moved any row since it was last measured. */
static void track_pushes(model *M)
{
    double d = 0.0;
    int c;
    for (c = 0; c < M->k; c++) d += fabs(M->lambda[c] - M->last_lambda[c]);
    memcpy(M->last_lambda, M->lambda, (size_t)M->k * sizeof *M->lambda);
    M->drift += d;
}

/* Whether inactive row i may be inside the tool: its gap when last measured, plus the change of
 * its q since, less what the pushes' changes since can have moved it, |W_i . dlambda| <=
 * wmax_i |dlambda|_1. Most candidates of a wide margin are far from every push: no product. */
static int maybe_inside(const model *M, int i, double tolerance)
{
    const double bound = M->seen_gap[i] + (M->q[i] - M->seen_q[i]) -
                         M->wmax[i] * (M->drift - M->seen_drift[i]);
    return !(bound >= -tolerance);
}

/* The contact problem of the tick (q set): one change at a time, the most pulling active row
 * leaves, else the deepest inactive one joins, until none is left (a strictly convex QP: the
 * solution is unique and continuous in q). Returns 1 when exact. */
static int solve_contact(model *M, double tolerance, fbf_haptic_info *info)
{
    const int limit = 4 * M->k + 16;
    double deepest = 0.0;
    int it, i, a;
    for (i = 0; i < M->k; i++) M->stuck[i] = 0;
    info->changes = 0;
    for (it = 0; it < limit; it++) {
        int worst = -1;
        double most = 0.0;
        solve_active(M);
        track_pushes(M);
        for (a = 0; a < M->m; a++)
            if (M->lambda[M->idx[a]] < most) most = M->lambda[M->idx[a]], worst = a;
        if (worst >= 0) {
            M->seen_drift[M->idx[worst]] = -HUGE_VAL; /* its last gap is of before it pushed */
            factor_remove(M, worst);
            info->changes++;
            continue;
        }
        most = -tolerance, deepest = 0.0;
        for (i = 0; i < M->k; i++) {
            double g;
            if (M->at[i] >= 0 || !maybe_inside(M, i, tolerance)) continue;
            g = gap_of(M, i);
            M->seen_gap[i] = g, M->seen_q[i] = M->q[i], M->seen_drift[i] = M->drift;
            deepest = fmax(deepest, -g);
            if (!M->stuck[i] && g < most) most = g, worst = i;
        }
        if (worst < 0) break;
        if (!factor_append(M, worst)) M->stuck[worst] = 1;
        else info->changes++;
    }
    info->penetration = deepest;
    return it < limit && deepest <= tolerance;
}

/* ---------------------------------------------------------------------------------------------
 * The tick.
 */

/* Whether the tick measures the tool's own distance (the closed forms: plane, box, sphere,
 * capsule, cylinder) rather than the rows' tangent planes (hulls and support functions, whose
 * libccd queries allocate). */
static int closed_form(const model *M)
{
    return M->tool.def.shape != FBF_TOOL_HULL && M->tool.def.shape != FBF_TOOL_SUPPORT;
}

/* q_c = phi_c(pose) - r0_c: phi_c the signed distance of y_c to the tool at the tick's pose
 * (closed forms), else to the row's tangent plane carried with the tool, n . (R^T (y - pos) -
 * p) in the tool's frame; the normal there goes to tick_normal. */
static void gaps_at(model *M, const double pos[3], const double R[9])
{
    int c, d;
    memcpy(M->tool.pos, pos, sizeof M->tool.pos);
    memcpy(M->tool.R, R, sizeof M->tool.R);
    for (c = 0; c < M->k; c++) {
        const double *y = M->y + 3 * c, *pl = M->plane + 6 * c;
        double phi = 0.0, *n = M->tick_normal + 3 * c;
        if (M->tool.def.shape == FBF_TOOL_PLANE) { /* the solid z <= 0 of its frame */
            for (d = 0; d < 3; d++) n[d] = R[3 * d + 2], phi += n[d] * (y[d] - pos[d]);
        } else if (M->tool.def.shape == FBF_TOOL_SPHERE) {
            const double r[3] = {y[0] - pos[0], y[1] - pos[1], y[2] - pos[2]};
            const double len = hypot(hypot(r[0], r[1]), r[2]); /* no overflow far away */
            phi = len - M->tool.def.radius;
            for (d = 0; d < 3; d++) n[d] = len > 0.0 ? r[d] / len : d == 2;
        } else if (closed_form(M)) {
            (void)fbf__tool_distance(&M->tool, y, HUGE_VAL, &phi, n); /* no failure there */
        } else {
            const double r[3] = {y[0] - pos[0], y[1] - pos[1], y[2] - pos[2]};
            for (d = 0; d < 3; d++) {
                phi += pl[3 + d] * (R[d] * r[0] + R[3 + d] * r[1] + R[6 + d] * r[2] - pl[d]);
                n[d] = R[3 * d] * pl[3] + R[3 * d + 1] * pl[4] + R[3 * d + 2] * pl[5];
            }
        }
        M->q[c] = phi - M->r0[c];
    }
}

/* The force and torque on the tool: -lambda_c n_c summed (the tool's normals at the tick), and
 * (y_c + its motion - pos) x that;
 * the motion of v_c is V (lambda - lambda0) at its rows. */
static void force_of(model *M, const double pos[3], double force[3], double torque[3])
{
    const size_t ld = (size_t)M->capacity;
    double *dl = M->x, *dense = M->z; /* scratch: lambda - lambda0, packed and whole */
    const int curved = closed_form(M) && M->tool.def.shape != FBF_TOOL_PLANE;
    int a, c, d, j, moved = 0;
    force[0] = force[1] = force[2] = 0.0;
    if (torque) torque[0] = torque[1] = torque[2] = 0.0;
    if (torque || curved)
        for (c = 0; c < M->k; c++)
            if ((dense[c] = M->lambda[c] - M->lambda0[c]) != 0.0)
                dl[moved] = dense[c], M->moved[moved++] = c;
    for (a = 0; a < M->m; a++) {
        double f[3], y[3], n[3], phi;
        const double lam = M->lambda[(c = M->idx[a])];
        memcpy(n, M->tick_normal + 3 * c, sizeof n);
        for (d = 0; d < 3; d++) { /* where v_c is: y_c + V (lambda - lambda0) */
            const double *Vcd = M->V + (3 * (size_t)c + (size_t)d) * ld;
            y[d] = M->y[3 * c + d];
            if (2 * moved > M->k) /* most rows: the whole row, vectorised */
                y[d] += fbf__dot(Vcd, dense, 0, M->k);
            else
                for (j = 0; j < moved; j++) y[d] += Vcd[M->moved[j]] * dl[j];
        }
        if (curved) /* the tool's normal where the vertex is, not where the sync left it */
            (void)fbf__tool_distance(&M->tool, y, HUGE_VAL, &phi, n);
        for (d = 0; d < 3; d++) f[d] = -lam * n[d], force[d] += f[d];
        if (!torque) continue;
        for (d = 0; d < 3; d++) y[d] -= pos[d];
        torque[0] += y[1] * f[2] - y[2] * f[1];
        torque[1] += y[2] * f[0] - y[0] * f[2];
        torque[2] += y[0] * f[1] - y[1] * f[0];
    }
}

static int finite3(const double v[3])
{
    return fbf__is_finite(v[0]) && fbf__is_finite(v[1]) && fbf__is_finite(v[2]);
}

static fbf_status tick_fail(fbf_haptic *h, fbf_status st, const char *what)
{
    fbf__message(h->error, sizeof h->error, "fbf_haptic_force: %s", what);
    return st;
}

/* A new model's force differs from the last tick's by what the old model's linearisation
 * missed since its sync (second order in the motion; a few % of the force for a probe sliding
 * fast over a coarse mesh, measured): a step the device would feel as a buzz at the frame rate.
 * So the difference at the first tick on a model is added back and faded out linearly over as
 * many ticks as the last model lasted (at most FBF__BLEND_MAX): the force stays continuous and
 * is the new model's from then on. */
#define FBF__BLEND_MAX 64
static void blend(fbf_haptic *h, int took, double force[3], double torque[3])
{
    double share;
    int d;
    if (took && h->have_last) {
        h->blend_ticks = h->ticks_on_model < 1 ? 1 : h->ticks_on_model > FBF__BLEND_MAX
                                                         ? FBF__BLEND_MAX : h->ticks_on_model;
        h->blend_left = h->blend_ticks;
        for (d = 0; d < 3; d++) {
            h->offset[d] = h->last_force[d] - force[d];
            h->offset_torque[d] = torque && h->last_had_torque ? h->last_torque[d] - torque[d]
                                                               : 0.0;
        }
    }
    if (took) h->ticks_on_model = 0;
    h->ticks_on_model++;
    share = h->blend_left > 0 ? (double)h->blend_left-- / h->blend_ticks : 0.0;
    for (d = 0; d < 3; d++) {
        h->info.correction[d] = share * h->offset[d];
        force[d] += h->info.correction[d];
        if (torque) torque[d] += share * h->offset_torque[d];
    }
    memcpy(h->last_force, force, sizeof h->last_force);
    if (torque) memcpy(h->last_torque, torque, sizeof h->last_torque);
    h->last_had_torque = torque != NULL;
    h->have_last = 1;
}

/* The pose of the tick is kept for the next sync. */
static void keep_pose(fbf_haptic *h, const double position[3], const double rotation[4])
{
    struct pose *p = &h->pose[h->poses.writer];
    memcpy(p->pos, position, sizeof p->pos);
    p->has_rot = rotation != NULL;
    if (rotation) memcpy(p->rot, rotation, sizeof p->rot);
    handoff_publish(&h->poses);
}

fbf_status fbf_haptic_force(fbf_haptic *h, const double position[3], const double rotation[4],
                            double force[3], double torque[3])
{
    model *M;
    double R[9], out[3], out_torque[3];
    int d, took;
    if (!h) return FBF_E_INVALID_ARGUMENT;
    if (!position || !force)
        return tick_fail(h, FBF_E_INVALID_ARGUMENT, "position or force is NULL");
    for (d = 0; d < 3; d++)
        if (!fbf__is_finite(position[d]))
            return tick_fail(h, FBF_E_NOT_FINITE, "the position is not finite");
    if (rotation && !fbf__quat_ok(rotation))
        return tick_fail(h, FBF_E_INVALID_ARGUMENT, "the rotation is not a unit quaternion "
                         "(to 1e-6)");
    took = handoff_take(&h->models);
    M = &h->slot[h->models.reader];
    fbf__quat_matrix(rotation ? rotation : M->rot, R);
    gaps_at(M, position, R);
    h->info.exact = solve_contact(M, 1e-9 * M->extent, &h->info);
    h->info.candidates = M->k;
    h->info.active = M->m;
    h->info.model = M->number;
    force_of(M, position, out, torque ? out_torque : NULL);
    if (!finite3(out) || (torque && !finite3(out_torque)))
        return tick_fail(h, FBF_E_NOT_FINITE, "the pose is too far from the model's for its "
                         "numbers (a force that is not finite)");
    blend(h, took, out, torque ? out_torque : NULL);
    memcpy(force, out, sizeof out);
    if (torque) memcpy(torque, out_torque, sizeof out_torque);
    keep_pose(h, position, rotation);
    h->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_haptic_get_info(const fbf_haptic *h, fbf_haptic_info *out)
{
    if (!h || !out) return FBF_E_INVALID_ARGUMENT;
    *out = h->info;
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * The sync: the model of the body's state now, into the writer's slot.
 */

/* The tool at the pose the last step reached (the body's tool may hold a failed step's). */
static fbf__tool tool_now(const fbf_haptic *h)
{
    const fbf_body *b = h->body;
    fbf__tool t = b->tools[h->tool];
    memcpy(t.pos, b->now.tool[h->tool].pos, sizeof t.pos);
    memcpy(t.rot, b->now.tool[h->tool].rot, sizeof t.rot);
    fbf__quat_matrix(t.rot, t.R);
    return t;
}

/* The reach of the rows: 1 % of the body and twice the tool's travel since the last sync (the
 * motion to expect until the next). */
static double margin_of(const fbf_haptic *h, const fbf__tool *t)
{
    const double *a = t->pos, *b = h->last_pos;
    return 0.01 * h->body->extent + 2.0 * sqrt((a[0] - b[0]) * (a[0] - b[0]) +
                                               (a[1] - b[1]) * (a[1] - b[1]) +
                                               (a[2] - b[2]) * (a[2] - b[2]));
}

/* Row c of vertex v at y with the tool's distance phi and normal n: its tangent plane in the
 * tool's frame (through the nearest point of the tool), and the step's force along it. A vertex
 * the tool pushes keeps the direction of the step's force (the normal of the step's last
 * linearisation, which may differ from n at the final position by the increment's sliding), so
 * that the tick at the sync's pose is the step's force. */
static void set_row(model *M, const fbf_body *b, const fbf__tool *t, int slot, int c, int v,
                    const double y[3], double phi, const double n[3])
{
    const double foot[3] = {y[0] - phi * n[0], y[1] - phi * n[1], y[2] - phi * n[2]};
    const double *f = b->now.contact_force + 3 * (v - 1);
    const double size = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    double *pl = M->plane + 6 * c, *dir = M->normal + 3 * c;
    int d;
    M->vertex[c] = v;
    memcpy(M->y + 3 * c, y, 3 * sizeof *y);
    memcpy(dir, n, 3 * sizeof *n);
    M->lambda0[c] = 0.0;
    if (b->now.contact_tool[v - 1] == slot && size > 0.0) {
        for (d = 0; d < 3; d++) dir[d] = f[d] / size;
        M->lambda0[c] = size;
    }
    fbf__tool_to_frame(t, foot, pl);
    for (d = 0; d < 3; d++)
        pl[3 + d] = t->R[d] * dir[0] + t->R[3 + d] * dir[1] + t->R[6 + d] * dir[2];
    M->touch[c] = 0.0;
    if (M->lambda0[c] > 0.0) /* the gap gaps_at will measure at the sync's pose */
        M->touch[c] = t->def.shape == FBF_TOOL_HULL || t->def.shape == FBF_TOOL_SUPPORT
                          ? phi * (dir[0] * n[0] + dir[1] * n[1] + dir[2] * n[2])
                          : phi;
}

/* The candidate rows: every vertex within the margin of the tool that it can push. Two passes
 * (count, then fill), so the slot is sized once. */
static fbf_status find_rows(fbf_haptic *h, model *M, const fbf__tool *t, double margin)
{
    fbf_body *b = h->body;
    fbf__step_ctx *ctx = fbf__body_ctx(b);
    int pass, v, k = 0;
    for (pass = 0; pass < 2; pass++) {
        k = 0;
        for (v = 1; v <= b->N; v++) {
            const double y[3] = {b->p.X[v], b->p.Y[v], b->p.Z[v]};
            double phi, n[3];
            fbf_status st = fbf__tool_distance(t, y, margin, &phi, n);
            if (st != FBF_OK) return st;
            if (!(phi < margin) || !fbf__contact_pushable(ctx, v, n)) continue;
            if (pass == 1) set_row(M, b, t, h->tool, k, v, y, phi, n);
            k++;
        }
        if (pass == 0 && model_reserve(M, &h->allocator, k) != FBF_OK) return FBF_E_NOMEM;
    }
    M->k = k;
    return FBF_OK;
}

/* W and V from the candidates' response columns, one vertex's at a time (the columns' pointer
 * holds until the next fetch); W made symmetric (H is, to rounding). */
static fbf_status compliance(fbf_haptic *h, model *M)
{
    fbf_body *b = h->body;
    const size_t ld = (size_t)M->capacity, len = (size_t)b->p.n + 1;
    int c, j, d, e;
    for (j = 0; j < M->k; j++) {
        const double *col, *nj = M->normal + 3 * j;
        fbf_status st = fbf__columns_get(&b->columns, &b->sys, &b->allocator, M->vertex[j], &col);
        if (st != FBF_OK) return st;
        for (c = 0; c < M->k; c++) {
            const int v = M->vertex[c];
            double w = 0.0;
            for (d = 0; d < 3; d++) {
                double u = 0.0;
                for (e = 0; e < 3; e++) u += nj[e] * col[(size_t)e * len + (size_t)(v + d * b->N)];
                M->V[(3 * (size_t)c + (size_t)d) * ld + (size_t)j] = u;
                w += M->normal[3 * c + d] * u;
            }
            M->W[(size_t)c * ld + (size_t)j] = w;
        }
    }
    for (c = 0; c < M->k; c++)
        for (j = 0; j < c; j++) {
            const double w = 0.5 * (M->W[(size_t)c * ld + j] + M->W[(size_t)j * ld + c]);
            M->W[(size_t)c * ld + j] = M->W[(size_t)j * ld + c] = w;
        }
    return FBF_OK;
}

/* r0 = W lambda0 + touch, and the active set of the sync (the rows the step pushes) factored.
 * The step's pushed rows count as touching at the sync: its volume Newton may leave one off the
 * tool within its tolerance (a gap of 1e-6 measured on a sliding probe, where the forces stay),
 * and the tick at the sync's pose must be the step's force, so that a handover does not jump. */
static void start_tick_state(model *M)
{
    const size_t ld = (size_t)M->capacity;
    int c, j;
    for (c = 0; c < M->k; c++) {
        double r = 0.0, w = 0.0;
        for (j = 0; j < M->k; j++) {
            r += M->W[(size_t)c * ld + j] * M->lambda0[j];
            w = fmax(w, fabs(M->W[(size_t)c * ld + j]));
        }
        M->r0[c] = r + M->touch[c];
        M->wmax[c] = w;
        M->at[c] = -1;
        M->seen_drift[c] = -HUGE_VAL; /* every row measured at the first tick */
        M->last_lambda[c] = M->lambda0[c];
    }
    M->drift = 0.0;
    M->m = 0;
    for (c = 0; c < M->k; c++)
        if (M->lambda0[c] > 0.0) (void)factor_append(M, c); /* a row that cannot join ticks in */
}

/* The model of the body's state now into the writer's slot, and published. */
static fbf_status build(fbf_haptic *h)
{
    model *M = &h->slot[h->models.writer];
    const fbf__tool t = tool_now(h);
    fbf_status st;
    if ((st = find_rows(h, M, &t, margin_of(h, &t))) != FBF_OK) return st;
    /* the candidates' columns are the haptic's: kept beyond the drag frames' cap, so a sync
     * solves only the new candidates' (src/columns.h) */
    st = fbf__columns_pin_set(&h->body->columns, &h->body->sys, &h->body->allocator,
                              FBF__PIN_HAPTIC, M->vertex, M->k);
    if (st != FBF_OK || (st = compliance(h, M)) != FBF_OK) return st;
    start_tick_state(M);
    memcpy(M->pos, t.pos, sizeof M->pos);
    memcpy(M->rot, t.rot, sizeof M->rot);
    M->tool = t; /* a hull's points are the body's; the ticks do not read them */
    memcpy(h->last_pos, t.pos, sizeof h->last_pos);
    M->extent = h->body->extent;
    M->number = ++h->syncs;
    handoff_publish(&h->models);
    return FBF_OK;
}

/* A model that could not be built: the body's message says why. */
static fbf_status build_fail(fbf_body *b, fbf_status st, const char *call)
{
    if (st == FBF_E_NOMEM)
        return fbf__body_fail(b, st, "%s: out of memory for the haptic model", call);
    return fbf__body_fail(b, st, "%s: a tool distance or a response column of the contact model "
                          "failed", call);
}

fbf_status fbf_haptic_sync(fbf_haptic *h)
{
    fbf_body *b;
    fbf_status st;
    if (!h) return FBF_E_INVALID_ARGUMENT;
    b = h->body;
    if (!b->tools || h->tool >= b->tool_slots || !b->tools[h->tool].used)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "fbf_haptic_sync: tool %d was removed",
                              h->tool);
    if (handoff_take(&h->poses) || h->pose_seen) { /* the device's newest pose */
        const struct pose *p = &h->pose[h->poses.reader];
        h->pose_seen = 1;
        st = fbf_body_set_tool_pose(b, h->tool, p->pos, p->has_rot ? p->rot
                                                                   : b->now.tool[h->tool].rot);
        if (st != FBF_OK) return st;
    }
    if ((st = fbf_body_step(b, 1)) != FBF_OK) return st;
    if ((st = build(h)) != FBF_OK) return build_fail(b, st, "fbf_haptic_sync");
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * Begin and end.
 */

/* Why the body or the tool cannot have a haptic (FBF_OK: it can). */
static fbf_status check_haptic(fbf_body *b, int id)
{
    int d, v;
    if (!FBF__HAVE_ATOMICS)
        return fbf__body_fail(b, FBF_E_UNSUPPORTED, "fbf_body_haptic_begin: this build has no "
                              "atomic operations (GCC, Clang or MSVC) for the thread handoff");
    if (!b->tools || id < 0 || id >= b->tool_slots || !b->tools[id].used)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "fbf_body_haptic_begin: tool %d does "
                              "not exist", id);
    if (b->mode != FBF_MODE_LINEAR)
        return fbf__body_fail(b, FBF_E_UNSUPPORTED, "fbf_body_haptic_begin: the haptic needs "
                              "linear mode (one factor for the body's life)");
    if (b->tools[id].def.friction != FBF_FRICTION_NONE)
        return fbf__body_fail(b, FBF_E_UNSUPPORTED, "fbf_body_haptic_begin: tool %d sticks; "
                              "the haptic models frictionless tools", id);
    for (d = 0; d < 3; d++) {
        for (v = 1; v <= b->N && b->p.Fixed[v + d * b->N] != 1; v++) {}
        if (v > b->N)
            return fbf__body_fail(b, FBF_E_UNSUPPORTED, "fbf_body_haptic_begin: no vertex is "
                                  "fixed in %c: the haptic needs every axis held by a fix",
                                  "xyz"[d]);
    }
    return FBF_OK;
}

fbf_status fbf_body_haptic_begin(fbf_body *b, int id, fbf_haptic **out)
{
    fbf_haptic *h;
    fbf_status st;
    if (out) *out = NULL;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__REFUSE_IF_BUSY(b, "fbf_body_haptic_begin");
    if (!out)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "fbf_body_haptic_begin: out is NULL");
    if ((st = check_haptic(b, id)) != FBF_OK) return st;
    if (!b->factored && (st = fbf_body_refactor(b)) != FBF_OK) return st;
    if (!(h = fbf__calloc(&b->allocator, 1, sizeof *h)))
        return fbf__body_fail(b, FBF_E_NOMEM, "fbf_body_haptic_begin: out of memory");
    h->allocator = b->allocator;
    h->body = b;
    h->tool = id;
    handoff_init(&h->models);
    handoff_init(&h->poses);
    memcpy(h->last_pos, b->now.tool[id].pos, sizeof h->last_pos);
    if ((st = build(h)) != FBF_OK) {
        fbf_haptic_end(h);
        return build_fail(b, st, "fbf_body_haptic_begin");
    }
    b->error[0] = '\0';
    *out = h;
    return FBF_OK;
}

void fbf_haptic_end(fbf_haptic *h)
{
    fbf_allocator a;
    int s;
    if (!h) return;
    a = h->allocator;
    fbf__columns_unpin_all(&h->body->columns, FBF__PIN_HAPTIC); /* back to the drag frames' LRU */
    for (s = 0; s < 3; s++) model_free(&h->slot[s], &a);
    fbf__free(&a, h);
}
