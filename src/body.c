/* The host API: creating a body, its boundary conditions, loads and read-outs (0-based). */
#include "body.h"
#include "cull.h"
#include "internal.h"
#include "validate.h"

#include <math.h>
#include <string.h>

fbf_body_def fbf_default_body_def(void)
{
    fbf_body_def def;
    memset(&def, 0, sizeof def);
    def.young[0] = def.young[1] = def.young[2] = 1.0;
    def.surface_tension = 0.0;
    def.density = 1.0;
    def.mode = FBF_MODE_LINEAR;
    def.fixed_stiffness = FBF_PAPER_FIXED_DIAGONAL;
    def.internal_cookie = FBF__COOKIE;
    return def;
}

double fbf_young_exponential(double young0, double strain, void *user)
{
    const double alpha = user ? *(const double *)user : 0.0;
    return young0 * exp(alpha * strain);
}

static fbf_status check_material(const fbf_body_def *def, char *err, size_t size)
{
    const double c[5] = {def->young[0], def->young[1], def->young[2], def->surface_tension,
                         def->density};
    int k;
    for (k = 0; k < 5; k++)
        if (!fbf__is_finite(c[k])) {
            fbf__message(err, size, "material constant %d (young x/y/z, surface_tension, "
                         "density) is not finite", k);
            return FBF_E_NOT_FINITE;
        }
    for (k = 0; k < 3; k++)
        if (!(def->young[k] > 0.0)) {
            fbf__message(err, size, "young[%d] = %g: must be > 0", k, def->young[k]);
            return FBF_E_INVALID_ARGUMENT;
        }
    if (def->surface_tension < 0.0 || def->density < 0.0) {
        fbf__message(err, size, "surface_tension and density must be >= 0");
        return FBF_E_INVALID_ARGUMENT;
    }
    if (!(def->fixed_stiffness > 0.0) || !fbf__is_finite(def->fixed_stiffness)) {
        fbf__message(err, size, "fixed_stiffness = %g: must be finite and > 0",
                     def->fixed_stiffness);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (!(def->fiber_cutoff >= 0.0) || !fbf__is_finite(def->fiber_cutoff)) {
        fbf__message(err, size, "fiber_cutoff = %g: must be finite and >= 0 (0: no cutoff)",
                     def->fiber_cutoff);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (def->mode != FBF_MODE_LINEAR && def->mode != FBF_MODE_NONLINEAR) {
        fbf__message(err, size, "mode %d is not an fbf_mode", (int)def->mode);
        return FBF_E_INVALID_ARGUMENT;
    }
    return FBF_OK;
}

static fbf_status check_def(const fbf_body_def *def, char *err, size_t size)
{
    fbf__mesh_view m;
    if (def->internal_cookie != FBF__COOKIE) {
        fbf__message(err, size, "def was not made by fbf_default_body_def()");
        return FBF_E_INVALID_ARGUMENT;
    }
    if (def->vertex_count < 4 || def->triangle_count < 4 || !def->positions || !def->triangles) {
        fbf__message(err, size, "need positions and triangles with vertex_count >= 4 and "
                     "triangle_count >= 4 (got %d and %d)", def->vertex_count, def->triangle_count);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (def->vertex_count > (0x7fffffff - 1) / 3 - 1 || def->triangle_count > 0x7fffffff / 3) {
        fbf__message(err, size, "too many vertices or triangles for int indices");
        return FBF_E_INVALID_ARGUMENT;
    }
    m.vertex_count = def->vertex_count;
    m.positions = def->positions;
    m.triangle_count = def->triangle_count;
    m.triangles = def->triangles;
    {
        fbf_status st = check_material(def, err, size);
        if (st != FBF_OK) return st;
        return fbf__validate_mesh(&m, def->allocator, err, size);
    }
}

static double *doubles(fbf_body *b, size_t count, int *ok)
{
    double *p = fbf__calloc(&b->allocator, count, sizeof *p);
    if (!p) *ok = 0;
    return p;
}

static fbf_status allocate_state(fbf_body *b)
{
    const size_t N = (size_t)b->N;
    int ok = 1, d;
    for (d = 0; d < 3; d++) {
        b->rest[d] = doubles(b, N + 1, &ok);
        b->backup[d] = doubles(b, N + 1, &ok);
    }
    b->target_force = doubles(b, 3 * N, &ok);
    b->applied_force = doubles(b, 3 * N, &ok);
    b->target_shift = doubles(b, 3 * N, &ok);
    b->applied_shift = doubles(b, 3 * N, &ok);
    b->backup_force = doubles(b, 3 * N, &ok);
    b->backup_shift = doubles(b, 3 * N, &ok);
    b->delta = doubles(b, 3 * N + 2, &ok);
    return ok ? FBF_OK : FBF_E_NOMEM;
}

static void set_paper_constants(fbf_body *b, const fbf_body_def *def)
{
    fbf_paper *p = &b->p;
    p->Yx = def->young[0];
    p->Yy = def->young[1];
    p->Yz = def->young[2];
    p->gamma = def->surface_tension;
    p->FixedDiagonal = def->fixed_stiffness;
    p->FiberCutoff = def->fiber_cutoff;
    if (def->mode == FBF_MODE_NONLINEAR && def->young_law) {
        p->YoungLaw = def->young_law;
        p->YoungUser = def->young_law_user;
    }
    p->X0 = b->rest[0];
    p->Y0 = b->rest[1];
    p->Z0 = b->rest[2];
}

fbf_status fbf__body_geometry(fbf_body *b)
{
    /* the faces passed fbf_vector_A at create and never change, nor do the neighborhoods */
    fbf_status st = fbf__face_areas(&b->p);
    if (st == FBF_OK) st = fbf_vector_S(&b->p);
    return st;
}

fbf_status fbf__body_cull(fbf_body *b)
{
    fbf_status st;
    int i;
    for (i = 0; i < b->N; i++) {
        b->xyz[3 * i] = b->p.X[i + 1];
        b->xyz[3 * i + 1] = b->p.Y[i + 1];
        b->xyz[3 * i + 2] = b->p.Z[i + 1];
    }
    st = fbf__cull_fibers(b->N, b->xyz, b->p.NFaces, b->triangles, &b->allocator, 0, b->kept,
                          &b->kept_pairs);
    if (st == FBF_OK) st = fbf_count_connections(&b->p);
    return st;
}

/* Culling state: the bitset (and its backup when re-culling), triangles and scratch. */
static fbf_status setup_culling(const fbf_body_def *def, fbf_body *b)
{
    const size_t bytes = fbf__cull_bitset_bytes(b->N);
    b->recull = def->recull_each_step && def->mode == FBF_MODE_NONLINEAR;
    b->kept = fbf__calloc(&b->allocator, bytes, 1);
    b->triangles = fbf__calloc(&b->allocator, 3 * (size_t)def->triangle_count, sizeof(int));
    b->xyz = fbf__calloc(&b->allocator, 3 * (size_t)b->N, sizeof(double));
    if (b->recull) b->backup_kept = fbf__calloc(&b->allocator, bytes, 1);
    if (!b->kept || !b->triangles || !b->xyz || (b->recull && !b->backup_kept))
        return FBF_E_NOMEM;
    memcpy(b->triangles, def->triangles, 3 * (size_t)def->triangle_count * sizeof(int));
    b->p.Kept = b->kept;
    return fbf__body_cull(b);
}

static fbf_status build(const fbf_body_def *def, fbf_body *b)
{
    fbf_status st;
    int i;
    if ((st = allocate_state(b)) != FBF_OK) return st;
    st = fbf_paper_init_mesh(&b->p, def->vertex_count, def->positions, def->triangle_count,
                             def->triangles, &b->allocator);
    if (st != FBF_OK) return st;
    for (i = 1; i <= b->N; i++) {
        b->rest[0][i] = b->p.X[i];
        b->rest[1][i] = b->p.Y[i];
        b->rest[2][i] = b->p.Z[i];
    }
    set_paper_constants(b, def);
    if (def->fiber_cutoff > 0.0 && (st = fbf_count_connections(&b->p)) != FBF_OK) return st;
    if (def->cull_concave && (st = setup_culling(def, b)) != FBF_OK) return st;
    st = fbf_vector_A(&b->p);
    if (st == FBF_OK) st = fbf_neighborhoods(&b->p);
    if (st == FBF_OK) st = fbf_vector_S(&b->p);
    return st;
}

fbf_status fbf_body_create_ex(const fbf_body_def *def, fbf_body **out, char *error,
                              size_t error_size)
{
    fbf_allocator a;
    fbf_body *b;
    fbf_status st;
    fbf__message(error, error_size, "%s", "");
    if (!out) {
        fbf__message(error, error_size, "out is NULL");
        return FBF_E_INVALID_ARGUMENT;
    }
    *out = NULL;
    if (!def) {
        fbf__message(error, error_size, "def is NULL");
        return FBF_E_INVALID_ARGUMENT;
    }
    if ((st = check_def(def, error, error_size)) != FBF_OK) {
        if (st == FBF_E_NOMEM)
            fbf__message(error, error_size, "out of memory while validating the mesh");
        return st;
    }
    a = fbf__allocator_or_default(def->allocator);
    b = fbf__calloc(&a, 1, sizeof *b);
    if (!b) {
        fbf__message(error, error_size, "out of memory for the body");
        return FBF_E_NOMEM;
    }
    b->allocator = a;
    b->N = def->vertex_count;
    b->mode = def->mode;
    b->density = def->density;
    if ((st = build(def, b)) != FBF_OK) {
        if (st == FBF_E_BAD_MESH && (def->fiber_cutoff > 0.0 || def->cull_concave))
            fbf__message(error, error_size, "fiber_cutoff %g or culling leaves a vertex without "
                         "fibers", def->fiber_cutoff);
        else if (st == FBF_E_BAD_MESH)
            fbf__message(error, error_size, "the mesh's vertex areas are degenerate (a triangle "
                         "or a vertex's area is zero or not representable)");
        else
            fbf__message(error, error_size, "%s while setting up the body", fbf_status_string(st));
        fbf_body_destroy(b);
        return st;
    }
    if ((st = fbf__system_choose(&b->sys, &b->p, &b->allocator, def->solver, def->bc,
                                 error, error_size)) != FBF_OK) {
        fbf_body_destroy(b);
        return st;
    }
    *out = b;
    return FBF_OK;
}

fbf_status fbf_body_create(const fbf_body_def *def, fbf_body **out)
{
    return fbf_body_create_ex(def, out, NULL, 0);
}

void fbf_body_destroy(fbf_body *b)
{
    fbf_allocator a;
    int d;
    if (!b) return;
    a = b->allocator;
    fbf__system_free(&b->sys);
    fbf_paper_free(&b->p);
    for (d = 0; d < 3; d++) {
        fbf__free(&a, b->rest[d]);
        fbf__free(&a, b->backup[d]);
    }
    fbf__free(&a, b->target_force);
    fbf__free(&a, b->applied_force);
    fbf__free(&a, b->target_shift);
    fbf__free(&a, b->applied_shift);
    fbf__free(&a, b->backup_force);
    fbf__free(&a, b->backup_shift);
    fbf__free(&a, b->delta);
    fbf__free(&a, b->kept);
    fbf__free(&a, b->backup_kept);
    fbf__free(&a, b->triangles);
    fbf__free(&a, b->xyz);
    fbf__free(&a, b);
}

/* Records the message of a failed call (or clears it) and returns st. */
static fbf_status fail(fbf_body *b, fbf_status st, const char *what, int value)
{
    fbf__message(b->error, sizeof b->error, "%s: %d", what, value);
    return st;
}

static int vertex_ok(const fbf_body *b, int v) { return v >= 0 && v < b->N; }

/* Axis d of vertex v changes between fixed and free. Prescribed displacements count from the rest
 * position and move in increments from what was applied: a newly fixed axis holds the vertex where
 * it is now (applied = target = its displacement), a freed axis drops its prescription. */
static void hold_where_it_is(fbf_body *b, int v, int d, int fixing)
{
    const double *now = d == 0 ? b->p.X : d == 1 ? b->p.Y : b->p.Z;
    const double u = fixing ? now[v + 1] - b->rest[d][v + 1] : 0.0;
    b->applied_shift[3 * v + d] = b->target_shift[3 * v + d] = u;
    if (u != 0.0) b->shifts_set = 1;
}

fbf_status fbf_body_fix(fbf_body *b, int vertex, unsigned axes)
{
    int d;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    if (!vertex_ok(b, vertex))
        return fail(b, FBF_E_INVALID_ARGUMENT, "vertex out of range", vertex);
    if (axes & ~FBF_AXIS_ALL)
        return fail(b, FBF_E_INVALID_ARGUMENT, "unknown axis bits", (int)axes);
    for (d = 0; d < 3; d++) {
        int *fixed = &b->p.Fixed[vertex + 1 + d * b->N];
        const int want = (axes >> d) & 1u;
        if (*fixed != want) {
            hold_where_it_is(b, vertex, d, want);
            b->factored = 0; /* the matrix changes: refactor at the next step */
        }
        *fixed = want;
    }
    b->error[0] = '\0';
    return FBF_OK;
}

static int finite3(const double v[3])
{
    return fbf__is_finite(v[0]) && fbf__is_finite(v[1]) && fbf__is_finite(v[2]);
}

fbf_status fbf_body_set_acceleration(fbf_body *b, const double a[3])
{
    if (!b) return FBF_E_INVALID_ARGUMENT;
    if (!a) return fail(b, FBF_E_INVALID_ARGUMENT, "acceleration is NULL", 0);
    if (!finite3(a)) return fail(b, FBF_E_NOT_FINITE, "acceleration component not finite", 0);
    memcpy(b->target_accel, a, sizeof b->target_accel);
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_set_force(fbf_body *b, int vertex, const double f[3])
{
    if (!b) return FBF_E_INVALID_ARGUMENT;
    if (!vertex_ok(b, vertex))
        return fail(b, FBF_E_INVALID_ARGUMENT, "vertex out of range", vertex);
    if (!f) return fail(b, FBF_E_INVALID_ARGUMENT, "force is NULL for vertex", vertex);
    if (!finite3(f)) return fail(b, FBF_E_NOT_FINITE, "force not finite on vertex", vertex);
    memcpy(b->target_force + 3 * vertex, f, 3 * sizeof *f);
    if (f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0) b->forces_set = 1;
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_set_displacement(fbf_body *b, int vertex, const double d[3])
{
    int k;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    if (!vertex_ok(b, vertex))
        return fail(b, FBF_E_INVALID_ARGUMENT, "vertex out of range", vertex);
    if (!d) return fail(b, FBF_E_INVALID_ARGUMENT, "displacement is NULL for vertex", vertex);
    if (!finite3(d)) return fail(b, FBF_E_NOT_FINITE, "displacement not finite on vertex", vertex);
    for (k = 0; k < 3; k++)
        if (d[k] != 0.0 && !b->p.Fixed[vertex + 1 + k * b->N])
            return fail(b, FBF_E_INVALID_ARGUMENT,
                        "prescribed displacement on an axis that is not fixed, vertex", vertex);
    memcpy(b->target_shift + 3 * vertex, d, 3 * sizeof *d);
    if (d[0] != 0.0 || d[1] != 0.0 || d[2] != 0.0) b->shifts_set = 1;
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_reset(fbf_body *b)
{
    const size_t n3 = 3 * (size_t)(b ? b->N : 0);
    int i;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    for (i = 1; i <= b->N; i++) {
        b->p.X[i] = b->rest[0][i];
        b->p.Y[i] = b->rest[1][i];
        b->p.Z[i] = b->rest[2][i];
    }
    memset(b->target_force, 0, n3 * sizeof(double));
    memset(b->applied_force, 0, n3 * sizeof(double));
    memset(b->target_shift, 0, n3 * sizeof(double));
    memset(b->applied_shift, 0, n3 * sizeof(double));
    memset(b->target_accel, 0, sizeof b->target_accel);
    memset(b->applied_accel, 0, sizeof b->applied_accel);
    /* forces_set and shifts_set stay: the last increment's values may still be in p.Force and
     * delta, and the steps only skip those loops while nothing was ever set */
    b->pressure = 0.0;
    b->error[0] = '\0';
    return fbf__body_geometry(b); /* the rest shape passed it at create */
}

int fbf_body_vertex_count(const fbf_body *b) { return b ? b->N : 0; }

int fbf_body_fiber_count(const fbf_body *b)
{
    long twice = 0;
    int i;
    if (!b) return 0;
    if (b->kept) return (int)b->kept_pairs;
    if (!b->p.Connections) return (int)((long)b->N * (b->N - 1) / 2);
    for (i = 1; i <= b->N; i++) twice += b->p.Connections[i];
    return (int)(twice / 2);
}

/* Copies 1-based per-axis arrays into 0-based interleaved xyz. */
static void interleave(const fbf_body *b, double *const axes[3], double *xyz)
{
    int i, d;
    for (i = 0; i < b->N; i++)
        for (d = 0; d < 3; d++) xyz[3 * i + d] = axes[d][i + 1];
}

fbf_status fbf_body_get_positions(const fbf_body *b, double *xyz)
{
    double *const axes[3] = {b ? b->p.X : NULL, b ? b->p.Y : NULL, b ? b->p.Z : NULL};
    if (!b || !xyz) return FBF_E_INVALID_ARGUMENT;
    interleave(b, axes, xyz);
    return FBF_OK;
}

fbf_status fbf_body_get_positions_f(const fbf_body *b, float *xyz)
{
    int i;
    if (!b || !xyz) return FBF_E_INVALID_ARGUMENT;
    for (i = 0; i < b->N; i++) {
        xyz[3 * i] = (float)b->p.X[i + 1];
        xyz[3 * i + 1] = (float)b->p.Y[i + 1];
        xyz[3 * i + 2] = (float)b->p.Z[i + 1];
    }
    return FBF_OK;
}

fbf_status fbf_body_get_rest_positions(const fbf_body *b, double *xyz)
{
    if (!b || !xyz) return FBF_E_INVALID_ARGUMENT;
    interleave(b, b->rest, xyz);
    return FBF_OK;
}

fbf_status fbf_body_get_displacements(const fbf_body *b, double *xyz)
{
    int i;
    if (!b || !xyz) return FBF_E_INVALID_ARGUMENT;
    for (i = 0; i < b->N; i++) {
        xyz[3 * i] = b->p.X[i + 1] - b->rest[0][i + 1];
        xyz[3 * i + 1] = b->p.Y[i + 1] - b->rest[1][i + 1];
        xyz[3 * i + 2] = b->p.Z[i + 1] - b->rest[2][i + 1];
    }
    return FBF_OK;
}

fbf_status fbf_body_get_vertex_areas(const fbf_body *b, double *xyz)
{
    double *const axes[3] = {b ? b->p.PerpendicularVertexX : NULL,
                             b ? b->p.PerpendicularVertexY : NULL,
                             b ? b->p.PerpendicularVertexZ : NULL};
    if (!b || !xyz) return FBF_E_INVALID_ARGUMENT;
    interleave(b, axes, xyz);
    return FBF_OK;
}

double fbf_body_pressure(const fbf_body *b) { return b ? b->pressure : NAN; }

double fbf_body_volume(const fbf_body *b)
{
    double v = 0.0;
    int k;
    if (!b) return NAN;
    /* divergence theorem: V = sum_k (s_a - s_1) . A_k / 3 (the A_k of a closed surface sum to
     * 0, so any origin gives V; vertex 1 keeps the products small far from the origin) */
    for (k = 1; k <= b->p.NFaces; k++) {
        int a = b->p.V[1][k];
        v += (b->p.X[a] - b->p.X[1]) * b->p.PerpendicularFaceX[k] +
             (b->p.Y[a] - b->p.Y[1]) * b->p.PerpendicularFaceY[k] +
             (b->p.Z[a] - b->p.Z[1]) * b->p.PerpendicularFaceZ[k];
    }
    return v / 3.0;
}

const char *fbf_body_last_error(const fbf_body *b)
{
    return b ? b->error : "body is NULL";
}

fbf_status fbf_body_get_timings(const fbf_body *b, fbf_timings *out)
{
    if (!b || !out) return FBF_E_INVALID_ARGUMENT;
    *out = b->timings;
    return FBF_OK;
}
