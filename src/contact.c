/* Unilateral frictionless contact with the rigid tools (contact.h; the method: docs/contact.md,
 * "One contact solve"). Per solve of an increment, with u0 the increment's solution under the
 * loads alone and F the contact forces of the last increments (total, on the vertices):
 *   u = u0 + H (F_new - F),  F_new = sum_c lambda_c n_c e_c,  lambda >= 0,
 *   gap_c = phi_c(y) + n_c . (u_c - y_c + x_c) >= 0,  lambda_c gap_c = 0,
 * linearised at y = x + u (the start plus the current guess) and repeated from the new y until
 * no vertex is inside a tool by more than 1e-9 of the body's extent (exact for planes in one
 * pass). H f is one solve of the paper's system with the load f and B_n = 0. */
#include "contact.h"

#include "step_ctx.h"
#include "common.h"
#include "dense_small.h"
#include "rows.h"
#include "tool.h"

#include <limits.h>
#include <math.h>
#include <string.h>

#define FBF__CONTACT_PASSES 10       /* relinearisations for curved tools */
#define FBF__ACTIVE_SET_ITERATIONS 200
#define FBF__BULK_ITERATIONS 20 /* then one change per iteration (bulk updates can cycle) */
#define FBF__PGS_SWEEPS 2000

/* The per-row arrays (the one list of them: reserve allocates, free_rows frees). */
static void free_rows(fbf__contact *c, const fbf_allocator *a)
{
    int **ints[10];
    double **doubles[9];
    int k;
    ints[0] = &c->vertex, ints[1] = &c->tool, ints[2] = &c->active, ints[3] = &c->kind;
    ints[4] = &c->owner, ints[5] = &c->index, ints[6] = &c->wdone, ints[7] = &c->frows;
    ints[8] = &c->prev_vertex, ints[9] = NULL;
    doubles[0] = &c->normal, doubles[1] = &c->q, doubles[2] = &c->lambda, doubles[3] = &c->rhs;
    doubles[4] = &c->z, doubles[5] = &c->mu, doubles[6] = &c->gy, doubles[7] = &c->prev_normal;
    doubles[8] = NULL;
    for (k = 0; ints[k]; k++) fbf__free(a, *ints[k]), *ints[k] = NULL;
    for (k = 0; doubles[k]; k++) fbf__free(a, *doubles[k]), *doubles[k] = NULL;
    c->capacity = 0;
}

/* The vectors of the solve (reserve allocates them). */
static void free_vectors(fbf__contact *c, const fbf_allocator *a)
{
    int j;
    fbf__free(a, c->u0), fbf__free(a, c->load), fbf__free(a, c->pending);
    fbf__free(a, c->vforce), fbf__free(a, c->forced), fbf__free(a, c->pins);
    fbf__free(a, c->hf), fbf__free(a, c->hf_stamp), fbf__free(a, c->hf_force);
    c->u0 = c->load = c->pending = c->vforce = c->hf = c->hf_force = NULL;
    c->forced = c->pins = c->hf_stamp = NULL;
    for (j = 0; j < 3; j++) fbf__free(a, c->w[j]), c->w[j] = NULL;
    c->vectors_ready = 0;
}

/* The vectors of the solve and its rows (up to 3 per vertex: a normal and, on a sticking tool,
 * two tangents). */
static fbf_status reserve(fbf__contact *c, const fbf_allocator *a, int rows, int n)
{
    c->allocator = a;
    if (!c->vectors_ready) { /* all or none: a failed allocation leaves nothing half made */
        const size_t N = (size_t)n / 3;
        int j, ok;
        c->u0 = fbf__calloc(a, (size_t)n + 1, sizeof(double));
        c->load = fbf__calloc(a, (size_t)n + 1, sizeof(double));
        c->pending = fbf__calloc(a, (size_t)n, sizeof(double)); /* 3N <= n */
        c->vforce = fbf__calloc(a, (size_t)n, sizeof(double));
        c->forced = fbf__calloc(a, N + 1, sizeof(int));
        c->pins = fbf__calloc(a, 4 * N + 1, sizeof(int));
        c->hf = fbf__calloc(a, 3 * N + 1, sizeof(double));
        c->hf_force = fbf__calloc(a, 3 * N, sizeof(double));
        c->hf_stamp = fbf__calloc(a, 3 * N + 1, sizeof(int));
        c->hf_clock = 1, c->hf_generation = 0; /* nothing known (generations start at 1) */
        for (j = 0; j < 3; j++) c->w[j] = fbf__calloc(a, N + 1, sizeof(double));
        ok = c->u0 && c->load && c->pending && c->vforce && c->forced && c->pins && c->hf &&
             c->hf_force && c->hf_stamp && c->w[0] && c->w[1] && c->w[2];
        if (!ok) {
            free_vectors(c, a);
            return FBF_E_NOMEM;
        }
        c->vectors_ready = 1;
    }
    if (rows <= c->capacity) return FBF_OK;
    free_rows(c, a);
    c->vertex = fbf__calloc(a, (size_t)rows, sizeof(int));
    c->tool = fbf__calloc(a, (size_t)rows, sizeof(int));
    c->active = fbf__calloc(a, (size_t)rows, sizeof(int));
    c->kind = fbf__calloc(a, (size_t)rows, sizeof(int));
    c->owner = fbf__calloc(a, (size_t)rows, sizeof(int));
    c->index = fbf__calloc(a, (size_t)rows, sizeof(int));
    c->normal = fbf__calloc(a, 3 * (size_t)rows, sizeof(double));
    c->q = fbf__calloc(a, (size_t)rows, sizeof(double));
    c->lambda = fbf__calloc(a, (size_t)rows, sizeof(double));
    c->rhs = fbf__calloc(a, (size_t)rows, sizeof(double));
    c->z = fbf__calloc(a, (size_t)rows, sizeof(double));
    c->mu = fbf__calloc(a, (size_t)rows, sizeof(double));
    c->gy = fbf__calloc(a, 3 * (size_t)rows, sizeof(double));
    c->wdone = fbf__calloc(a, (size_t)rows, sizeof(int));
    c->frows = fbf__calloc(a, (size_t)rows, sizeof(int));
    c->prev_vertex = fbf__calloc(a, (size_t)rows, sizeof(int));
    c->prev_normal = fbf__calloc(a, 3 * (size_t)rows, sizeof(double));
    c->prev_k = -1;
    if (!c->prev_vertex || !c->prev_normal || !c->frows || !c->wdone || !c->gy || !c->vertex ||
        !c->tool || !c->active || !c->kind || !c->owner || !c->index || !c->normal || !c->q ||
        !c->lambda || !c->rhs || !c->z || !c->mu)
        return FBF_E_NOMEM; /* capacity stays 0: the next call frees and tries again */
    c->capacity = rows;
    return FBF_OK;
}

/* The k x k matrices for the rows found, with room for half as many more: a press gains a few
 * rows an increment, and each new size would allocate and zero three k x k matrices. */
static fbf_status reserve_matrices(fbf__contact *c, const fbf_allocator *a, int rows)
{
    const int k = rows + rows / 2;
    if (rows <= c->matrix_capacity) return FBF_OK;
    fbf__free(a, c->W), fbf__free(a, c->block), fbf__free(a, c->factor);
    c->matrix_capacity = 0;
    c->W = fbf__calloc(a, (size_t)k * (size_t)k, sizeof(double));
    c->block = fbf__calloc(a, (size_t)k * (size_t)k, sizeof(double));
    c->factor = fbf__calloc(a, (size_t)k * (size_t)k, sizeof(double));
    if (!c->W || !c->block || !c->factor) return FBF_E_NOMEM;
    c->matrix_capacity = k;
    return FBF_OK;
}

void fbf__contact_forget(fbf__contact *c)
{
    c->prev_k = -1;
    c->hf_generation = 0;
    c->factor_m = 0;
    c->volume_ready = 0;
}

void fbf__contact_free(fbf__contact *c, const fbf_allocator *a)
{
    free_rows(c, a);
    fbf__free(a, c->W), fbf__free(a, c->factor), fbf__free(a, c->block);
    free_vectors(c, a);
    memset(c, 0, sizeof *c);
}

/* ---------------------------------------------------------------------------------------------
 * Vectors of the system (1-based, x blocks of N then the pressure at n).
 */

static const double *axis_of(const fbf__step_ctx *ctx, int d)
{
    return d == 0 ? ctx->p->X : d == 1 ? ctx->p->Y : ctx->p->Z;
}

static void vertex_of(const fbf__step_ctx *ctx, const double *u, int v, double out[3])
{
    out[0] = u[v], out[1] = u[v + ctx->N], out[2] = u[v + 2 * ctx->N];
}

/* load = H load (the paper's system, B_n = 0, no prescribed displacement increment). */
static fbf_status respond(fbf__step_ctx *ctx, double *load)
{
    load[ctx->p->n] = 0.0;
    return fbf__system_solve(ctx->sys, load, NULL);
}

/* ---------------------------------------------------------------------------------------------
 * Candidates: every vertex within reach of a tool at y = x + u that its free axes can move out
 * of the tool.
 *
 * A vertex fixed in some axes (issue 21) moves along its free axes only, x = x_fixed + P s with
 * P the projector on them, so its non-penetration g(x) >= 0 linearises to
 * g + (P n) . du >= 0: the row's gradient is P n. Its row keeps the tool's normal n as its
 * direction all the same: the response columns are zero on fixed axes (ELIMINATE: a load there
 * is the support's, src/solve.c; PENALTY: 1/fixed_stiffness, the paper's give), so W and the
 * motion are those of P n, and the force lambda n is the frictionless tool's, normal to it,
 * whose part (I - P) n lambda the support carries: src/reactions.c takes the contact force at
 * the fixed axes into the reactions. Nothing here reads the stiffness but through the columns,
 * so it holds for any model whose fixed axes are eliminated.
 * A vertex whose free axes are (nearly) tangent to the tool, |P n| <= FBF__BLOCKED_NORMAL (fixed
 * in all axes, or fixed in z under a z plate), cannot be pushed out: no row (its W would be
 * zero), it stays where its support holds it, inside the tool, and the step reports it
 * (fbf_step_stats.tool_blocked_vertices). Rigid tool against rigid support, the push on it is
 * not determined; it is taken as 0: the support carries what the body's pushed neighbours pull.
 */

/* 1e-4: the tool within 0.006 degrees of tangent to the free axes. A vertex with |P n| = s
 * moves 1/s times its depth along its free axes to leave the tool and its W entry is s^2 of a
 * free vertex's: 1e-8, well above the active set's pivot floor (1e-12), and a push of 10^4 times
 * the depth is already a wedge no support takes. */
#define FBF__BLOCKED_NORMAL 1e-4

/* Whether the host fixed axis d of vertex v (a pin, FBF__PIN, is not a fix). */
static int fixed_axis(const fbf__step_ctx *ctx, int v, int d)
{
    return ctx->p->Fixed[v + d * ctx->N] == 1;
}

/* How many of v's axes are free. */
static int free_axes(const fbf__step_ctx *ctx, int v)
{
    return !fixed_axis(ctx, v, 0) + !fixed_axis(ctx, v, 1) + !fixed_axis(ctx, v, 2);
}

/* Whether the tool's normal n at v has no part the vertex's free axes can move along: P n = 0
 * (to FBF__BLOCKED_NORMAL). */
static int blocked(const fbf__step_ctx *ctx, int v, const double n[3])
{
    double pn = 0.0;
    int d;
    if (free_axes(ctx, v) == 3) return 0;
    for (d = 0; d < 3; d++)
        if (!fixed_axis(ctx, v, d)) pn += n[d] * n[d];
    return !(sqrt(pn) > FBF__BLOCKED_NORMAL);
}

int fbf__contact_pushable(const fbf__step_ctx *ctx, int v, const double n[3])
{
    return free_axes(ctx, v) > 0 && !blocked(ctx, v, n);
}

/* The nearest tool to the point y within margin: its slot (or -1), phi and n. */
static fbf_status nearest_tool(const fbf__step_ctx *ctx, const double y[3], double margin,
                               int *slot,
                               double *phi, double n[3])
{
    int t;
    *slot = -1;
    *phi = HUGE_VAL;
    for (t = 0; t < ctx->tool_slots; t++) {
        double f, m[3];
        fbf_status st;
        if (!ctx->tools[t].used) continue;
        if ((st = fbf__tool_distance(&ctx->tools[t], y, margin, &f, m)) != FBF_OK) return st;
        if (f < *phi && f < margin) *slot = t, *phi = f, memcpy(n, m, sizeof m);
    }
    return FBF_OK;
}

/* Two unit tangents t1, t2 with (n, t1, t2) orthonormal. */
static void tangents(const double n[3], double t1[3], double t2[3])
{
    const double a[3] = {fabs(n[0]) < 0.6 ? 1.0 : 0.0, fabs(n[0]) < 0.6 ? 0.0 : 1.0, 0.0};
    double d = a[0] * n[0] + a[1] * n[1] + a[2] * n[2], len = 0.0;
    int k;
    for (k = 0; k < 3; k++) t1[k] = a[k] - d * n[k], len += t1[k] * t1[k];
    len = sqrt(len);
    for (k = 0; k < 3; k++) t1[k] /= len;
    t2[0] = n[1] * t1[2] - n[2] * t1[1];
    t2[1] = n[2] * t1[0] - n[0] * t1[2];
    t2[2] = n[0] * t1[1] - n[1] * t1[0];
}

static void add_row(fbf__contact *c, int v, int slot, int kind, int owner, const double d[3],
                    double q, int active)
{
    const int r = c->k++;
    c->vertex[r] = v, c->tool[r] = slot, c->kind[r] = kind, c->owner[r] = owner;
    memcpy(c->normal + 3 * r, d, 3 * sizeof *d);
    c->q[r] = q;
    c->active[r] = active;
}

/* The tangents a stuck vertex's free axes can move along, t[0..count-1]: both of (n, t1, t2)
 * for a vertex free in all axes; for two free axes a, b the one direction of their plane normal
 * to n, (-n_b, n_a) / |P n| (its n . t = 0: a tangent of the tool); none for one free axis. A
 * grip along a fixed axis would be a row nothing moves (a zero row of W). */
static int free_tangents(const fbf__step_ctx *ctx, int v, const double n[3], double t[2][3])
{
    int d, a = -1, b = -1;
    double len;
    if (free_axes(ctx, v) == 3) {
        tangents(n, t[0], t[1]);
        return 2;
    }
    if (free_axes(ctx, v) < 2) return 0;
    for (d = 0; d < 3; d++)
        if (!fixed_axis(ctx, v, d)) {
            if (a < 0) a = d;
            else b = d;
        }
    len = hypot(n[a], n[b]); /* > FBF__BLOCKED_NORMAL: the vertex has a push row */
    t[0][0] = t[0][1] = t[0][2] = 0.0;
    t[0][a] = -n[b] / len;
    t[0][b] = n[a] / len;
    return 1;
}

/* A vertex stuck to a sticking tool keeps its point of the tool: a tangent row per free
 * tangent (free_tangents) whose gap is the tangential distance from y to where the tool has
 * carried that point. */
static void stick_rows(fbf__step_ctx *ctx, int v, int slot, const double y[3], const double n[3],
                       int owner)
{
    double target[3], t[2][3];
    const int count = free_tangents(ctx, v, n, t);
    int d, j;
    fbf__tool_from_frame(&ctx->tools[slot], ctx->now->stick_point + 3 * (v - 1), target);
    for (j = 0; j < count; j++) {
        double q = 0.0;
        for (d = 0; d < 3; d++) q += t[j][d] * (y[d] - target[d]);
        add_row(ctx->contact, v, slot, FBF__ROW_STICK, owner, t[j], q,
                ctx->contact->active[owner]);
    }
}

/* c's rows and their gaps q linearised at y = x + u (u: ucur, or u0 on the first pass). */
static fbf_status find_candidates(fbf__step_ctx *ctx, const double *u, double margin)
{
    fbf__contact *c = ctx->contact;
    fbf_status st;
    int v;
    if ((st = reserve(c, ctx->allocator, 3 * ctx->N, ctx->p->n)) != FBF_OK) return st;
    c->k = 0;
    for (v = 1; v <= ctx->N; v++) {
        double y[3], phi, n[3];
        int slot, d, owner;
        if (free_axes(ctx, v) == 0) continue; /* its support holds it: blocked */
        vertex_of(ctx, u, v, y);
        for (d = 0; d < 3; d++) y[d] += ctx->start[d][v];
        if ((st = nearest_tool(ctx, y, margin, &slot, &phi, n)) != FBF_OK) return st;
        if (slot < 0 || blocked(ctx, v, n)) continue;
        owner = c->k;
        add_row(c, v, slot, FBF__ROW_PUSH, owner, n, phi,
                phi < 0.0 || ctx->now->contact_tool[v - 1] == slot);
        if (ctx->tools[slot].def.friction == FBF_FRICTION_STICK &&
            ctx->now->stick_tool[v - 1] == slot)
            stick_rows(ctx, v, slot, y, n, owner);
    }
    return reserve_matrices(c, ctx->allocator, c->k);
}

/* The old force on vertex v (1-based) still in u0: f = F_old(v) while unreleased, else 0. */
static void old_force(const fbf__step_ctx *ctx, int v, double f[3])
{
    int d;
    for (d = 0; d < 3; d++)
        f[d] = ctx->contact->unreleased ? ctx->now->contact_force[3 * (v - 1) + d] : 0.0;
}

/* c->hf at the rows' vertices and axes not known yet, the axes along which a row's direction has
 * a part (a plate's rows: z alone, a third of the reads): (H F_old) there, from the forced
 * vertices' columns read at those entries only (the gaps need u0 there, not a pass over all n).
 * Kept for the increment's later solves (its corrector, the volume Newton's), whose rows are
 * mostly the same: H F_old is the same while the factor and F_old are (keep_old_response).
 * Each entry is summed in the same order whichever solve computes it. */
static fbf_status old_response_at_rows(fbf__step_ctx *ctx)
{
    fbf__contact *c = ctx->contact;
    const size_t len = (size_t)ctx->p->n + 1;
    int *missing = c->index, count = 0; /* v + e N; c->index is free until the active set */
    int i, j, d, e;
    for (j = 0; j < c->k; j++)
        for (e = 0; e < 3; e++) {
            const int at = c->vertex[j] + e * ctx->N;
            if (c->normal[3 * j + e] == 0.0 || c->hf_stamp[at] == c->hf_clock) continue;
            c->hf_stamp[at] = c->hf_clock, c->hf[at] = 0.0, missing[count++] = at;
        }
    for (i = 0; c->unreleased && count && i < c->nforced; i++) {
        const double *col;
        double f[3];
        fbf_status st = fbf__columns_get(ctx->columns, ctx->sys, ctx->allocator, c->forced[i],
                                         &col);
        if (st != FBF_OK) return st;
        old_force(ctx, c->forced[i], f);
        for (d = 0; d < 3; d++) { /* the push's axis: a plate's is one */
            const double *cd = col + d * len;
            if (f[d] == 0.0) continue;
            for (j = 0; j < count; j++) /* the response's axis e at the row's vertex v */
                c->hf[missing[j]] += f[d] * cd[missing[j]];
        }
    }
    return FBF_OK;
}

/* q_c -= n_c . (u_c - u0_c): the gap as a function of the forces added to the free solution
 * u0 (c->u0 less the old forces' response while unreleased). */
static fbf_status gaps_from_u0(fbf__step_ctx *ctx, const double *u)
{
    fbf__contact *c = ctx->contact;
    fbf_status st = old_response_at_rows(ctx);
    int j, d;
    if (st != FBF_OK) return st;
    for (j = 0; j < c->k; j++) {
        double a[3], a0[3];
        const double *n = c->normal + 3 * j;
        double hf[3];
        vertex_of(ctx, u, c->vertex[j], a);
        vertex_of(ctx, c->u0, c->vertex[j], a0);
        vertex_of(ctx, c->hf, c->vertex[j], hf);
        for (d = 0; d < 3; d++) /* an axis the direction has no part along adds nothing */
            if (n[d] != 0.0) c->q[j] -= n[d] * (a[d] - (a0[d] - hf[d]));
    }
    return FBF_OK;
}

/* The candidates as rows on the factor (src/rows.h): a push or a grip along its direction. */
static fbf__rows rows_of(const fbf__contact *c)
{
    fbf__rows r;
    r.k = c->k;
    r.vertex = c->vertex;
    r.dir = c->normal;
    r.axis = NULL;
    return r;
}

/* Column j of W (the rows' gaps' response to a push of row j), on first need: the active set
 * reads only the columns of active rows, so a candidate that never pushes costs no solve. */
static fbf_status fill_column(fbf__step_ctx *ctx, int j)
{
    fbf__contact *c = ctx->contact;
    const fbf__rows rows = rows_of(c);
    fbf_status st = fbf__rows_w_column(ctx, &rows, j, c->W);
    if (st == FBF_OK) c->wdone[j] = 1;
    return st;
}

/* The columns of the active rows (all rows: every = 1). */
static fbf_status fill_columns(fbf__step_ctx *ctx, int every)
{
    fbf__contact *c = ctx->contact;
    fbf_status st;
    int j;
    for (j = 0; j < c->k; j++)
        if ((every || c->active[j]) && !c->wdone[j] && (st = fill_column(ctx, j)) != FBF_OK)
            return st;
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * The LCP  g = q + W lambda >= 0, lambda >= 0, lambda . g = 0.
 */

/* M = the symmetric part of W's block on the rows idx (m x m, row-major). */
static void gather(const fbf__contact *c, const int *idx, int m, double *M)
{
    int i, j;
    for (i = 0; i < m; i++)
        for (j = 0; j < m; j++)
            M[i * m + j] = 0.5 * (c->W[(size_t)idx[i] * c->k + idx[j]] +
                                  c->W[(size_t)idx[j] * c->k + idx[i]]);
}

/* The contact's blocks are positive definite to 1e-12 of their scale, else semidefinite (a whole
 * surface in contact: PGS). */
#define FBF__CONTACT_PIVOT_FLOOR 1e-12

static int spd_solve(const double *M, int m, const double *r, double *x, double *L)
{
    if (!fbf__spd_factor(M, m, L, FBF__CONTACT_PIVOT_FLOOR)) return 0;
    fbf__spd_solve(L, m, r, x);
    return 1;
}

/* alpha = S^-1 t for the f x f Schur complement. An axis the rows do not touch (its row and
 * column of S zero) keeps alpha = 0 if nothing pushes the body along it (net 0: the body may
 * sit anywhere along it, and stays); with a net load it is not held: 0. */
static int schur_solve(const double *S, int f, const double *t, const int *pushed,
                       double alpha[3], double *L)
{
    double Sr[9], tr[3], ar[3], big = 0.0;
    int keep[3], r = 0, i, j;
    for (j = 0; j < f; j++) big = fmax(big, S[j * f + j]);
    for (j = 0; j < f; j++) {
        alpha[j] = 0.0;
        if (S[j * f + j] > 1e-12 * big) keep[r++] = j;
        else if (pushed[j]) return 0;
    }
    for (i = 0; i < r; i++) {
        tr[i] = t[keep[i]];
        for (j = 0; j < r; j++) Sr[i * r + j] = S[keep[i] * f + keep[j]];
    }
    if (r && !spd_solve(Sr, r, tr, ar, L)) return 0;
    for (i = 0; i < r; i++) alpha[keep[i]] = ar[i];
    return 1;
}

/* The saddle system whole, when M alone is singular (a row that only the translation moves: the
 * pinned vertex pressed along its pinned axis): [M G; G^T 0] by dense elimination. */
static int saddle(fbf__contact *c, const fbf_allocator *a, const int *idx, int m,
                  const double *rhs, const double *net, double *x, double alpha[3])
{
    const int f = c->floating, n = m + f;
    double *A = fbf__calloc(a, (size_t)n * (size_t)n + (size_t)n, sizeof(double)), *z;
    int i, j, ok;
    if (!A) {
        c->nomem = 1; /* the caller says FBF_E_NOMEM, not that the tools do not hold it */
        return 0;
    }
    z = A + (size_t)n * (size_t)n;
    for (i = 0; i < m; i++) {
        for (j = 0; j < m; j++) A[i * n + j] = c->block[i * m + j];
        for (j = 0; j < f; j++)
            A[i * n + m + j] = A[(m + j) * n + i] = c->normal[3 * idx[i] + c->axis[j]];
        z[i] = rhs[i];
    }
    for (j = 0; j < f; j++) z[m + j] = -net[j];
    ok = fbf__dense_solve(A, n, z);
    for (i = 0; ok && i < m; i++) x[i] = z[i];
    for (j = 0; ok && j < f; j++) alpha[j] = z[m + j];
    fbf__free(a, A);
    return ok;
}

/* The saddle point of the active rows idx (block M = c->block) with the floating axes' rigid
 * translations alpha (a body that only tools hold, docs/contact.md, Eq. C4):
 *   M x + G alpha = rhs,  G^T x = -net,  G[i][j] = the row's direction along floating axis j,
 * by the Schur complement G^T M^-1 G (f <= 3). 0 when M is not positive definite or the rows
 * do not hold every floating axis. */
static int kkt(fbf__contact *c, const fbf_allocator *a, const int *idx, int m,
               const double *rhs, const double *net, double *x, double alpha[3])
{
    const int f = c->floating;
    double S[9] = {0.0}, t[3] = {0.0}, Ls[9];
    int i, j, l;
    if (!fbf__spd_factor(c->block, m, c->factor, FBF__CONTACT_PIVOT_FLOOR))
        return f > 0 && saddle(c, a, idx, m, rhs, net, x, alpha);
    fbf__spd_solve(c->factor, m, rhs, x);
    if (f == 0) return 1;
    for (j = 0; j < f; j++) { /* Y_j = M^-1 G_j */
        double *y = c->gy + (size_t)j * c->capacity;
        for (i = 0; i < m; i++) y[i] = c->normal[3 * idx[i] + c->axis[j]];
        fbf__spd_solve(c->factor, m, y, y);
    }
    for (j = 0; j < f; j++) {
        t[j] = net[j];
        for (i = 0; i < m; i++) t[j] += c->normal[3 * idx[i] + c->axis[j]] * x[i];
        for (l = 0; l < f; l++) {
            S[j * f + l] = 0.0;
            for (i = 0; i < m; i++)
                S[j * f + l] += c->normal[3 * idx[i] + c->axis[j]] *
                                c->gy[(size_t)l * c->capacity + i];
        }
    }
    if (!schur_solve(S, f, t, c->pushed, alpha, Ls)) return 0;
    for (j = 0; j < f; j++)
        for (i = 0; i < m; i++) x[i] -= c->gy[(size_t)j * c->capacity + i] * alpha[j];
    return 1;
}

static double gap(const fbf__contact *c, const double *W, int i)
{
    double g = c->q[i];
    int j;
    for (j = 0; j < c->k; j++)
        if (c->lambda[j] != 0.0) g += W[(size_t)i * c->k + j] * c->lambda[j];
    for (j = 0; j < c->floating; j++) g += c->normal[3 * i + c->axis[j]] * c->alpha[j];
    return g;
}

/* Projected Gauss-Seidel: the fallback for a semidefinite W (a whole surface in contact). */
static void pgs(fbf__contact *c, const double *W)
{
    int sweep, i;
    for (sweep = 0; sweep < FBF__PGS_SWEEPS; sweep++) {
        double change = 0.0, size = 0.0;
        for (i = 0; i < c->k; i++) {
            const double wii = W[(size_t)i * c->k + i];
            double l;
            if (!(wii > 0.0)) continue;
            l = c->lambda[i] - gap(c, W, i) / wii;
            if (c->kind[i] == FBF__ROW_PUSH) l = l > 0.0 ? l : 0.0; /* a push */
            else if (!(c->lambda[c->owner[i]] > 0.0)) l = 0.0; /* no push, no grip */
            change = fmax(change, fabs(l - c->lambda[i]));
            size = fmax(size, fabs(l));
            c->lambda[i] = l;
        }
        if (change <= 1e-14 * size) break;
    }
    for (i = 0; i < c->k; i++) c->active[i] = c->lambda[c->owner[i]] > 0.0;
}

/* One solve of the active block: lambda_A = W_AA^-1 (-q_A), lambda = 0 elsewhere; idx[0..*count-1]
 * the active rows. 0: W_AA is not positive definite. */
static int solve_active(fbf__contact *c, int *idx, int *count)
{
    int m = 0, i;
    c->alpha[0] = c->alpha[1] = c->alpha[2] = 0.0;
    for (i = 0; i < c->k; i++) {
        c->lambda[i] = 0.0;
        if (c->active[i]) idx[m] = i, c->rhs[m] = -c->q[i], m++;
    }
    *count = m;
    if (c->floating == 0 && m > 0 && m == c->factor_m &&
        !memcmp(idx, c->frows, (size_t)m * sizeof *idx)) { /* the same block as last time */
        fbf__spd_solve(c->factor, m, c->rhs, c->mu);
        for (i = 0; i < m; i++) c->lambda[idx[i]] = c->mu[i];
        return 1;
    }
    c->factor_m = 0;
    if (m == 0) return c->floating == 0; /* a floating body needs a contact */
    gather(c, idx, m, c->block);
    if (!kkt(c, c->allocator, idx, m, c->rhs, c->net, c->mu, c->alpha)) return 0;
    if (c->floating == 0) { /* c->factor is W_AA's Cholesky: the volume Newton may reuse it */
        memcpy(c->frows, idx, (size_t)m * sizeof *idx);
        c->factor_m = m;
    }
    for (i = 0; i < m; i++) c->lambda[idx[i]] = c->mu[i];
    return 1;
}

/* A floating body whose active rows cannot hold it: the inactive normal row with the smallest
 * gap joins (its tangents with it); 0 when there is none. */
static int hold_more(fbf__contact *c)
{
    int i, best = -1;
    for (i = 0; i < c->k; i++)
        if (c->kind[i] == FBF__ROW_PUSH && !c->active[i] && (best < 0 || c->q[i] < c->q[best]))
            best = i;
    if (best < 0) return 0;
    for (i = 0; i < c->k; i++)
        if (c->owner[i] == best) c->active[i] = 1;
    return 1;
}

/* A normal row and its tangents in or out of the active set together. */
static void set_active(fbf__contact *c, int row, int on)
{
    int i;
    for (i = 0; i < c->k; i++)
        if (c->owner[i] == row) c->active[i] = on;
}

/* gap(c, c->W, i) with the forces of the active rows idx[0..m-1] (ascending; the others are 0):
 * the same terms in the same order, m of them instead of k. */
static double active_gap(const fbf__contact *c, const int *idx, int m, int i)
{
    const double *Wi = c->W + (size_t)i * c->k;
    double g = c->q[i];
    int t;
    for (t = 0; t < m; t++)
        if (c->lambda[idx[t]] != 0.0) g += Wi[idx[t]] * c->lambda[idx[t]];
    for (t = 0; t < c->floating; t++) g += c->normal[3 * i + c->axis[t]] * c->alpha[t];
    return g;
}

/* The primal-dual active set's bulk update (Hintermueller, Ito, Kunisch 2002): every push that
 * pulls leaves, every vertex not pushed and inside joins. Returns the rows changed. The active
 * rows are those solve_active solved, idx[0..m-1]: the set changes only after the gaps. */
static int bulk_update(fbf__contact *c, const int *idx, int m, double tolerance)
{
    int i, changed = 0;
    for (i = 0; i < c->k; i++) {
        if (c->kind[i] != FBF__ROW_PUSH) continue;
        if (c->active[i] && c->lambda[i] < 0.0) set_active(c, i, 0), changed++;
        else if (!c->active[i] && active_gap(c, idx, m, i) < -tolerance)
            set_active(c, i, 1), changed++;
    }
    return changed;
}

/* Projected Gauss-Seidel over every column of W. */
static fbf_status pgs_all(fbf__step_ctx *ctx)
{
    fbf_status st = fill_columns(ctx, 1);
    ctx->contact->factor_m = 0; /* the factor is not of the answer's active set */
    if (st == FBF_OK) pgs(ctx->contact, ctx->contact->W);
    return st;
}

/* Primal-dual active set: bulk updates first (a ring of vertices joins at once), then, should
 * they cycle, one change at a time: release the most pulling contact, else add the most
 * violated gap. */
static fbf_status active_set(fbf__step_ctx *ctx, double tolerance)
{
    fbf__contact *c = ctx->contact;
    fbf_status st;
    int it, i, *idx = c->index;
    for (it = 0; it < FBF__ACTIVE_SET_ITERATIONS; it++) {
        int worst = -1, m;
        double most = 0.0;
        c->iterations = it + 1;
        if ((st = fill_columns(ctx, 0)) != FBF_OK) return st;
        if (!solve_active(c, idx, &m)) {
            if (c->floating == 0) return pgs_all(ctx);
            if (!hold_more(c)) { /* nothing left to hold it */
                c->unheld = 1;
                return FBF_OK;
            }
            continue;
        }
        if (it < FBF__BULK_ITERATIONS) {
            if (bulk_update(c, idx, m, tolerance) == 0) return FBF_OK;
            continue;
        }
        for (i = 0; i < c->k; i++) /* a push that pulls: release it (and its grip) */
            if (c->kind[i] == FBF__ROW_PUSH && c->active[i] && c->lambda[i] < most)
                most = c->lambda[i], worst = i;
        if (worst < 0) { /* else the deepest gap of a vertex not pushed */
            most = -tolerance;
            for (i = 0; i < c->k; i++) {
                const double g =
                    c->kind[i] != FBF__ROW_PUSH || c->active[i] ? 0.0 : gap(c, c->W, i);
                if (g < most) most = g, worst = i;
            }
            if (worst < 0) return FBF_OK;
        }
        set_active(c, worst, !c->active[worst]);
    }
    if (c->floating == 0) return pgs_all(ctx); /* cycling */
    c->unheld = 1;
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * The solve.
 */

/* Over the vertices inside a tool at the solution u (measured exactly, at the tools' poses):
 * the deepest of those a tool may push and, unless held is NULL, how many of the others
 * (blocked: their supports hold them) are inside by more than `tolerance`, and the deepest of
 * those. */
static fbf_status penetrations(fbf__step_ctx *ctx, const double *u, double tolerance,
                               double *depth, int *held, double *held_depth)
{
    fbf_status st;
    int v;
    *depth = *held_depth = 0.0;
    if (held) *held = 0;
    for (v = 1; v <= ctx->N; v++) {
        double y[3], phi, n[3];
        int slot, d;
        if (!held && free_axes(ctx, v) == 0) continue; /* blocked whatever the tool */
        vertex_of(ctx, u, v, y);
        for (d = 0; d < 3; d++) y[d] += ctx->start[d][v];
        if ((st = nearest_tool(ctx, y, 0.0, &slot, &phi, n)) != FBF_OK) return st;
        if (slot < 0) continue;
        if (!blocked(ctx, v, n)) {
            *depth = fmax(*depth, -phi);
        } else if (held && -phi > tolerance) {
            ++*held;
            *held_depth = fmax(*held_depth, -phi);
        }
    }
    return FBF_OK;
}

/* The largest penetration of a vertex a tool may push at the solution u. */
static fbf_status worst_penetration(fbf__step_ctx *ctx, const double *u, double *depth)
{
    double held_depth;
    return penetrations(ctx, u, 0.0, depth, NULL, &held_depth);
}

/* u[1..3N] += the floating axes' rigid translations t (t[j] along c->axis[j]). */
static void translate(const fbf__step_ctx *ctx, const double t[3], double *u)
{
    const fbf__contact *c = ctx->contact;
    int j, i;
    for (j = 0; j < c->floating; j++)
        for (i = 1; i <= ctx->N; i++) u[i + c->axis[j] * ctx->N] += t[j];
}

/* The volume Newton's contact forces for the active rows, when the active set's own factor is
 * W_AA's (no floating axis): c->mu, c->zmu and, per vertex, c->vforce = sum mu_c n_c; 0 when
 * not (fbf__contact_volume_direction then does it all). The same sums as there, so both ways
 * give the same mu. */
static int volume_forces(fbf__step_ctx *ctx)
{
    fbf__contact *c = ctx->contact;
    const fbf__rows rows = rows_of(c);
    double zmu = 0.0;
    int j, m = 0, i, d;
    fbf__rows_pressure(ctx, &rows, c->z);
    for (j = 0; j < c->k; j++) {
        c->mu[j] = 0.0;
        if (c->lambda[c->owner[j]] > 0.0) c->index[m] = j, c->rhs[m] = c->z[j], m++;
    }
    if (m == 0 || c->floating || m != c->factor_m ||
        memcmp(c->index, c->frows, (size_t)m * sizeof *c->index))
        return 0;
    if (!fbf__is_finite(fbf__rows_volume_forces(c->factor, m, c->rhs, ctx->sys->SZ, c->q)))
        return 0; /* the direction says why */
    for (i = 0; i < m; i++) c->mu[c->index[i]] = c->q[i], zmu += c->z[c->index[i]] * c->q[i];
    c->zmu = zmu;
    c->beta[0] = c->beta[1] = c->beta[2] = 0.0;
    memset(c->vforce, 0, 3 * (size_t)ctx->N * sizeof *c->vforce);
    for (j = 0; j < c->k; j++)
        for (d = 0; d < 3; d++)
            c->vforce[3 * (c->vertex[j] - 1) + d] += c->mu[j] * c->normal[3 * j + d];
    return 1;
}

/* x[1..len-1] += sum_t a_t col_t[.], up to 4 terms a pass: the columns are read as before, but
 * x is read and written once per 4 columns instead of once per column (the terms are added to
 * each x[i] in their order, so the sum has the bits of one pass per column). The loops take two
 * elements a step: GCC's -O2 vectorises those, not a loop that needs a remainder. */
typedef struct column_sum {
    double *x;
    size_t len;
    const double *col[4];
    double a[4];
    int terms;
} column_sum;

static void sum4(double *restrict x, const double *const *col, const double *a, size_t len)
{
    const double *restrict c0 = col[0], *restrict c1 = col[1];
    const double *restrict c2 = col[2], *restrict c3 = col[3];
    const double a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3];
    size_t i;
    for (i = 1; i + 1 < len; i += 2) {
        x[i] = x[i] + a0 * c0[i] + a1 * c1[i] + a2 * c2[i] + a3 * c3[i];
        x[i + 1] = x[i + 1] + a0 * c0[i + 1] + a1 * c1[i + 1] + a2 * c2[i + 1] + a3 * c3[i + 1];
    }
    for (; i < len; i++) x[i] = x[i] + a0 * c0[i] + a1 * c1[i] + a2 * c2[i] + a3 * c3[i];
}

static void sum1(double *restrict x, const double *restrict col, double a, size_t len)
{
    size_t i;
    for (i = 1; i + 1 < len; i += 2) x[i] += a * col[i], x[i + 1] += a * col[i + 1];
    for (; i < len; i++) x[i] += a * col[i];
}

static void sum_flush(column_sum *s)
{
    int t;
    if (s->terms == 4) sum4(s->x, s->col, s->a, s->len);
    else
        for (t = 0; t < s->terms; t++) sum1(s->x, s->col[t], s->a[t], s->len);
    s->terms = 0;
}

static void sum_add(column_sum *s, const double *col, double a)
{
    s->col[s->terms] = col, s->a[s->terms++] = a;
    if (s->terms == 4) sum_flush(s);
}

static void flush_both(column_sum *sum_u, column_sum *sum_load)
{
    sum_flush(sum_u);
    if (sum_load) sum_flush(sum_load);
}

/* sum_u += H f and, unless sum_load is NULL, sum_load += H g, f and g on vertex v: the terms of
 * v's columns that either needs (a plate pushes along one axis: a third of the reads). A column
 * in a sum must stay held until its flush: the contact's pinned ones do (src/columns.h); another
 * is flushed at once, and flushes what came before it first. */
static fbf_status add_responses(fbf__step_ctx *ctx, int v, const double f[3], const double g[3],
                                column_sum *sum_u, column_sum *sum_load)
{
    const size_t len = (size_t)ctx->p->n + 1;
    const int pinned = fbf__columns_pinned(ctx->columns, FBF__PIN_CONTACT, v);
    const double *col;
    int d;
    fbf_status st;
    if (!pinned) flush_both(sum_u, sum_load);
    if ((st = fbf__columns_get(ctx->columns, ctx->sys, ctx->allocator, v, &col)) != FBF_OK)
        return st;
    for (d = 0; d < 3; d++) {
        if (f[d] == 0.0 && g[d] == 0.0) continue;
        sum_add(sum_u, col + d * len, f[d]);
        if (sum_load && g[d] != 0.0) sum_add(sum_load, col + d * len, g[d]);
    }
    if (!pinned) flush_both(sum_u, sum_load);
    return FBF_OK;
}

/* c->pending = F_new = sum lambda_c n_c e_c (0-based 3N), no grip without its push. */
static void new_forces(fbf__step_ctx *ctx)
{
    fbf__contact *c = ctx->contact;
    int j, d;
    memset(c->pending, 0, 3 * (size_t)ctx->N * sizeof(double));
    for (j = 0; j < c->k; j++) /* no push, no grip */
        if (c->kind[j] != FBF__ROW_PUSH && !(c->lambda[c->owner[j]] > 0.0)) c->lambda[j] = 0.0;
    for (j = 0; j < c->k; j++)
        for (d = 0; d < 3; d++)
            c->pending[3 * (c->vertex[j] - 1) + d] += c->lambda[j] * c->normal[3 * j + d];
}

/* u = u0 + H (F_new - F_old) (+ the floating axes' translation), F_new from the active set
 * into c->pending, F_old the old forces while unreleased: one pass over the columns of the
 * vertices whose force changes, per vertex (a stuck vertex's three rows read its columns once).
 * When the body wants the volume direction (c->volume_next), H (sum mu n) is summed in the
 * same pass into c->load (c->volume_ready). */
static fbf_status apply_forces(fbf__step_ctx *ctx, double *u)
{
    fbf__contact *c = ctx->contact;
    const double none[3] = {0.0, 0.0, 0.0};
    const int fuse = c->volume_next && c->k > 0 && volume_forces(ctx);
    const size_t len = (size_t)ctx->p->n + 1;
    column_sum sum_u = {NULL, 0, {NULL}, {0.0}, 0}, sum_load = {NULL, 0, {NULL}, {0.0}, 0};
    fbf_status st;
    int v, d;
    new_forces(ctx);
    memcpy(u, c->u0, len * sizeof *u);
    if (fuse) memset(c->load, 0, len * sizeof *c->load);
    sum_u.x = u, sum_load.x = c->load, sum_u.len = sum_load.len = len;
    for (v = 1; v <= ctx->N; v++) {
        const double *g = fuse ? c->vforce + 3 * (v - 1) : none;
        double f[3];
        old_force(ctx, v, f);
        for (d = 0; d < 3; d++) f[d] = c->pending[3 * (v - 1) + d] - f[d];
        if (f[0] == 0.0 && f[1] == 0.0 && f[2] == 0.0 && g[0] == 0.0 && g[1] == 0.0 &&
            g[2] == 0.0)
            continue;
        if ((st = add_responses(ctx, v, f, g, &sum_u, fuse ? &sum_load : NULL)) != FBF_OK)
            return st;
    }
    flush_both(&sum_u, &sum_load);
    translate(ctx, c->alpha, u);
    c->volume_ready = fuse;
    return FBF_OK;
}

/* c->hf stands while the factor and F_old are those it was summed for (linear mode: F_old
 * unreleased), else it starts again (nonlinear mode: every increment, as zeros). */
static void keep_old_response(fbf__step_ctx *ctx)
{
    fbf__contact *c = ctx->contact;
    const size_t bytes = 3 * (size_t)ctx->N * sizeof *c->hf_force;
    if (c->unreleased && c->hf_generation == ctx->sys->generation &&
        !memcmp(c->hf_force, ctx->now->contact_force, bytes))
        return;
    memcpy(c->hf_force, ctx->now->contact_force, bytes);
    c->hf_generation = c->unreleased ? ctx->sys->generation : 0;
    if (++c->hf_clock == INT_MAX) { /* every stamp is older than the clock again */
        memset(c->hf_stamp, 0, (3 * (size_t)ctx->N + 1) * sizeof *c->hf_stamp);
        c->hf_clock = 1;
    }
}

/* u0 = u, the old contact forces F in it. Linear mode keeps its factor, so H F comes from the
 * forced vertices' columns: it is released in the pass that applies the new forces
 * (apply_forces: u = u0 + H (F_new - F)), and the gaps read it at the rows' vertices only
 * (gaps_from_u0); nonlinear mode's factor is new every increment, so one solve now. Which way
 * never depends on what the column cache happens to hold, so a body that failed a step and its
 * twin that never tried it compute the same bits. */
static fbf_status release_old_forces(fbf__step_ctx *ctx, const double *u)
{
    fbf__contact *c = ctx->contact;
    int i, d;
    memcpy(c->u0, u, ((size_t)ctx->p->n + 1) * sizeof *u);
    c->nforced = 0;
    for (i = 0; i < ctx->N; i++) {
        const double *f = ctx->now->contact_force + 3 * i;
        if (f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0) c->forced[c->nforced++] = i + 1;
    }
    c->unreleased = ctx->mode == FBF_MODE_LINEAR;
    keep_old_response(ctx);
    if (c->unreleased) return FBF_OK;
    memset(c->load, 0, ((size_t)ctx->p->n + 1) * sizeof(double));
    for (i = 0; i < ctx->N; i++)
        for (d = 0; d < 3; d++) c->load[i + 1 + d * ctx->N] = -ctx->now->contact_force[3 * i + d];
    {
        fbf_status st = respond(ctx, c->load);
        if (st != FBF_OK) return st;
    }
    for (i = 1; i <= ctx->p->n; i++) c->u0[i] += c->load[i];
    return FBF_OK;
}

/* The largest |u_v|: the root of the largest square (sqrt is monotone and correctly rounded, so
 * the same bits as the largest root, one root instead of N). */
static double largest_motion(const fbf__step_ctx *ctx, const double *u)
{
    double m = 0.0;
    int v;
    for (v = 1; v <= ctx->N; v++) {
        double a[3], r2;
        vertex_of(ctx, u, v, a);
        r2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
        if (r2 > m) m = r2;
    }
    return sqrt(m);
}

/* ---------------------------------------------------------------------------------------------
 * Bodies that only tools hold (fiberfluid.h, fbf_body_step): an axis without a fixed vertex has
 * one vertex pinned in the factor (ctx->pin, src/body_step.c) and its rigid translation is an
 * unknown of the contact problem, with the equality that the contact forces balance the
 * increment's net load along it (the pin then carries nothing; the FETI idea).
 */

/* The floating axes and the net free load along each: the increment's loads (ctx->rhs) less the
 * contact forces released into them. */
static void floating_axes(fbf__step_ctx *ctx)
{
    fbf__contact *c = ctx->contact;
    int d, i;
    c->floating = 0;
    for (d = 0; d < 3; d++) {
        double net = 0.0, size = 0.0;
        if (!ctx->pin[d]) continue;
        for (i = 1; i <= ctx->N; i++) {
            const double f = ctx->rhs[i + d * ctx->N] - ctx->now->contact_force[3 * (i - 1) + d];
            net += f;
            size += fabs(f);
        }
        c->axis[c->floating] = d;
        c->pushed[c->floating] = fabs(net) > 1e-12 * size; /* beyond the loads' rounding */
        c->net[c->floating++] = net;
    }
}

/* No contact and a net load along a floating axis (beyond rounding of the loads). */
static int unbalanced(const fbf__step_ctx *ctx)
{
    const fbf__contact *c = ctx->contact;
    int j;
    for (j = 0; j < c->floating; j++)
        if (c->pushed[j]) return 1;
    return 0;
}

static fbf_status not_held(fbf__step_ctx *ctx)
{
    const fbf__contact *c = ctx->contact;
    int j;
    char axes[4] = "";
    for (j = 0; j < c->floating; j++) axes[j] = "xyz"[c->axis[j]], axes[j + 1] = '\0';
    return fbf__step_fail(ctx, FBF_E_SINGULAR, "no vertex is fixed in %s and the tools do not hold "
                          "the body there: fix a vertex, or move a tool against it", axes);
}

/* The contact's columns are its own, beyond the cache's cap (src/columns.h): those of its rows'
 * vertices (active, and candidates whose columns were solved) and of the vertices whose old
 * forces it releases. Those that stop being either go back to the LRU. */
static fbf_status pin(fbf__step_ctx *ctx)
{
    fbf__contact *c = ctx->contact;
    int j, count = 0;
    for (j = 0; j < c->k; j++) c->pins[count++] = c->vertex[j];
    for (j = 0; c->unreleased && j < c->nforced; j++) c->pins[count++] = c->forced[j];
    return fbf__columns_pin_set(ctx->columns, ctx->sys, ctx->allocator, FBF__PIN_CONTACT, c->pins,
                                count);
}

/* Whether the rows found are those of the last solve with the same factor (their W and the
 * active block's Cholesky stand: the corrector of a linear-mode increment, a tool that holds
 * still), and remembers them for the next. */
static int same_rows(fbf__step_ctx *ctx)
{
    fbf__contact *c = ctx->contact;
    const int same = c->k == c->prev_k && c->prev_generation == ctx->sys->generation &&
                     !memcmp(c->vertex, c->prev_vertex, (size_t)c->k * sizeof *c->vertex) &&
                     !memcmp(c->normal, c->prev_normal, 3 * (size_t)c->k * sizeof *c->normal);
    memcpy(c->prev_vertex, c->vertex, (size_t)c->k * sizeof *c->vertex);
    memcpy(c->prev_normal, c->normal, 3 * (size_t)c->k * sizeof *c->normal);
    c->prev_k = c->k;
    c->prev_generation = ctx->sys->generation;
    return same;
}

/* Whether every push is along its tool's normal at the solution u, to FBF__NORMAL_SETTLED: a
 * frictionless tool pushes along its normal where the vertex ends, not where the pass
 * linearised it (a vertex that slid over a curved tool within the increment would keep a
 * tangential force of the slide over the radius: 5 % of the force on a probe sliding by a
 * fiftieth of its radius, measured). The smooth curved shapes only (spheres, capsules): planes
 * and faces keep their normal, and at an edge (boxes, hulls, a cylinder's rims) the normal is
 * not continuous, so a pass cannot settle it. */
#define FBF__NORMAL_SETTLED 1e-9 /* the angle's sine */
static fbf_status normals_settled(fbf__step_ctx *ctx, const double *u, int *settled)
{
    const fbf__contact *c = ctx->contact;
    int j, d;
    *settled = 1;
    for (j = 0; j < c->k && *settled; j++) {
        const double *n = c->normal + 3 * j;
        double y[3], phi, m[3];
        fbf_status st;
        const fbf_tool_shape shape = ctx->tools[c->tool[j]].def.shape;
        if (c->kind[j] != FBF__ROW_PUSH || !(c->lambda[j] > 0.0)) continue;
        if (shape != FBF_TOOL_SPHERE && shape != FBF_TOOL_CAPSULE) continue; /* flat faces */
        vertex_of(ctx, u, c->vertex[j], y);
        for (d = 0; d < 3; d++) y[d] += ctx->start[d][c->vertex[j]];
        st = fbf__tool_distance(&ctx->tools[c->tool[j]], y, HUGE_VAL, &phi, m);
        if (st != FBF_OK) return st;
        *settled = hypot(hypot(n[1] * m[2] - n[2] * m[1], n[2] * m[0] - n[0] * m[2]),
                         n[0] * m[1] - n[1] * m[0]) <= FBF__NORMAL_SETTLED;
    }
    return FBF_OK;
}

/* The passes from the guess u = p->B: candidates, W and the active set at y = x + u, until no
 * vertex is inside a tool. */
static fbf_status settle(fbf__step_ctx *ctx)
{
    fbf__contact *c = ctx->contact;
    double *u = ctx->p->B, depth = 0.0;
    const double tolerance = 1e-9 * ctx->extent;
    fbf_status st = FBF_OK;
    int pass, settled;
    for (pass = 0; pass < FBF__CONTACT_PASSES; pass++) {
        /* reach: twice the increment's motion and 1 % of the body (a vertex beyond it that
         * enters a tool all the same is a candidate of the next pass) */
        const double margin = 2.0 * largest_motion(ctx, u) + 0.01 * ctx->extent;
        c->volume_ready = 0;
        if ((st = find_candidates(ctx, u, margin)) != FBF_OK || (st = pin(ctx)) != FBF_OK)
            return st;
        if (c->k == 0) { /* no tool near the guess: the old forces released, none new */
            c->alpha[0] = c->alpha[1] = c->alpha[2] = 0.0;
            if ((st = apply_forces(ctx, u)) != FBF_OK) return st;
            if ((st = worst_penetration(ctx, u, &depth)) != FBF_OK) return st;
            if (depth > tolerance) continue; /* released, it springs into a tool: again there */
            if (unbalanced(ctx)) return not_held(ctx);
            break;
        }
        if ((st = gaps_from_u0(ctx, u)) != FBF_OK) return st;
        if (!same_rows(ctx)) { /* W's columns and the factor are of other rows: start again */
            memset(c->wdone, 0, (size_t)c->k * sizeof *c->wdone);
            c->factor_m = 0;
        }
        c->unheld = c->nomem = 0;
        if ((st = active_set(ctx, tolerance)) != FBF_OK) return st;
        if (c->nomem) return fbf__step_fail(ctx, FBF_E_NOMEM, "out of memory in the contact");
        if (c->unheld) return not_held(ctx);
        if ((st = apply_forces(ctx, u)) != FBF_OK) return st;
        if ((st = worst_penetration(ctx, u, &depth)) != FBF_OK) return st;
        if (depth <= tolerance && (pass + 1 == FBF__CONTACT_PASSES ||
                                   (st = normals_settled(ctx, u, &settled)) != FBF_OK || settled))
            break;
    }
    if (st != FBF_OK) return st;
    if (depth > tolerance)
        return fbf__step_fail(ctx, FBF_E_DIVERGED, "a vertex stays %.3g inside a tool after %d "
                              "linearisations of the contact: take more increments",
                              depth, FBF__CONTACT_PASSES);
    return FBF_OK;
}

fbf_status fbf__contact_solve(fbf__step_ctx *ctx)
{
    fbf__contact *c = ctx->contact;
    fbf_status st;
    if ((st = reserve(c, ctx->allocator, 1, ctx->p->n)) != FBF_OK) return st;
    c->iterations = 0; /* an increment with no candidate does not run the active set */
    if ((st = release_old_forces(ctx, ctx->p->B)) != FBF_OK) return st;
    /* the first guess keeps the old forces (p->B): released, a vertex a curved tool pushed would
     * fall back through it, past its axis, where the normal turns round */
    c->pressure_moved = 0.0;
    floating_axes(ctx);
    return settle(ctx);
}

fbf_status fbf__contact_resolve(fbf__step_ctx *ctx)
{
    fbf__contact *c = ctx->contact;
    int i, d;
    for (d = 0; d < 3; d++) /* the Newton's pressure response joins the free solution */
        for (i = 1; i <= ctx->N; i++)
            c->u0[i + d * ctx->N] += c->pressure_moved * ctx->sys->Z[d][i];
    c->u0[ctx->p->n] += c->pressure_moved;
    c->pressure_moved = 0.0;
    c->volume_next = 1; /* the volume Newton that called it goes on from this solve */
    return settle(ctx);
}

/* u = the shape now from the increment's start, in ctx->contact->load (no longer H mu n). */
static double *shape_now(fbf__step_ctx *ctx)
{
    double *u = ctx->contact->load;
    int v, d;
    ctx->contact->volume_ready = 0;
    for (d = 0; d < 3; d++)
        for (v = 1; v <= ctx->N; v++) u[v + d * ctx->N] = axis_of(ctx, d)[v] - ctx->start[d][v];
    return u;
}

fbf_status fbf__contact_penetration(fbf__step_ctx *ctx, double *depth)
{
    return worst_penetration(ctx, shape_now(ctx), depth);
}

fbf_status fbf__contact_blocked(fbf__step_ctx *ctx, int *count, double *depth)
{
    double pushed;
    return penetrations(ctx, shape_now(ctx), 1e-9 * ctx->extent, &pushed, count, depth);
}

/* ---------------------------------------------------------------------------------------------
 * The volume Newton with the active contacts held.
 */

fbf_status fbf__contact_volume_direction(fbf__step_ctx *ctx, double ***w)
{
    fbf__contact *c = ctx->contact;
    const fbf__rows rows = rows_of(c);
    const double SZ = ctx->sys->SZ;
    double zmu = 0.0;
    int j, m = 0, i;
    fbf_status st;
    if (c->volume_ready) { /* mu and H (sum mu n) from the forces' pass (apply_forces) */
        fbf__rows_direction(ctx, c->zmu, c->load, c->w);
        *w = c->w;
        return FBF_OK;
    }
    c->zmu = 0.0;
    fbf__rows_pressure(ctx, &rows, c->z);
    for (j = 0; j < c->k; j++) {
        c->mu[j] = 0.0;
        if (c->lambda[c->owner[j]] > 0.0) c->index[m] = j, c->rhs[m] = -c->z[j], m++;
    }
    *w = ctx->sys->Z;
    if (m == 0) return FBF_OK;
    if (m == c->factor_m && !memcmp(c->index, c->frows, (size_t)m * sizeof *c->index)) {
        /* the contact's own factor: (W_AA + z z^T / SZ)^-1 (-z) = -SZ / (SZ + z.y) y, y =
         * W_AA^-1 z (Sherman-Morrison) */
        for (i = 0; i < m; i++) c->rhs[i] = c->z[c->index[i]];
        if (!fbf__is_finite(fbf__rows_volume_forces(c->factor, m, c->rhs, SZ, c->q)))
            return fbf__step_fail(ctx, FBF_E_DIVERGED, "the tools hold the surface so that the "
                                  "volume cannot be kept: take more increments");
        c->beta[0] = c->beta[1] = c->beta[2] = 0.0;
    } else {
        const double none[3] = {0.0, 0.0, 0.0}; /* a pressure has no net force */
        gather(c, c->index, m, c->block); /* W_AA + z z^T / SZ: the volume row released */
        for (i = 0; i < m; i++)
            for (j = 0; j < m; j++)
                c->block[i * m + j] += c->z[c->index[i]] * c->z[c->index[j]] / SZ;
        c->nomem = 0;
        c->factor_m = 0; /* c->factor becomes this block's */
        if (!kkt(c, ctx->allocator, c->index, m, c->rhs, none, c->q, c->beta)) {
            if (c->nomem) return fbf__step_fail(ctx, FBF_E_NOMEM, "out of memory in the contact");
            return fbf__step_fail(ctx, FBF_E_DIVERGED, "the tools hold the surface so that the "
                                  "volume cannot be kept: take more increments");
        }
    }
    for (i = 0; i < m; i++) c->mu[c->index[i]] = c->q[i], zmu += c->z[c->index[i]] * c->q[i];
    c->zmu = zmu;
    memset(c->load, 0, ((size_t)ctx->p->n + 1) * sizeof *c->load); /* H (sum mu n e), cached */
    if ((st = fbf__rows_add(ctx, &rows, c->mu, c->load)) != FBF_OK) return st;
    translate(ctx, c->beta, c->load);
    fbf__rows_direction(ctx, zmu, c->load, c->w);
    *w = c->w;
    return FBF_OK;
}

void fbf__contact_volume_step(fbf__step_ctx *ctx, double step)
{
    fbf__contact *c = ctx->contact;
    int j, d;
    c->pressure_moved += step * (1.0 + c->zmu / ctx->sys->SZ); /* w's part along Z */
    for (j = 0; j < c->k; j++)
        for (d = 0; d < 3; d++)
            c->pending[3 * (c->vertex[j] - 1) + d] += step * c->mu[j] * c->normal[3 * j + d];
}
