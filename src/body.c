/* The host API: creating a body, its boundary conditions, loads and read-outs (0-based). */
#include "body.h"

#include "assembly.h"
#include "common.h"
#include "reactions.h"
#include "cull.h"
#include "geometry.h"
#include "step_checks.h"
#include "validate.h"
#include "volume.h"

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * The def and its size (fiberfluid.h, "ABI rules").
 */

/* The smallest def: the two bookkeeping fields and vertex_count. */
#define DEF_MIN_SIZE (offsetof(fbf_body_def, vertex_count) + sizeof(int))

static fbf_body_def library_defaults(void)
{
    fbf_body_def def;
    memset(&def, 0, sizeof def);
    def.struct_size = sizeof def;
    def.header_version = FBF_VERSION_NUMBER;
    def.young[0] = def.young[1] = def.young[2] = 1.0;
    def.surface_tension = 0.0;
    def.density = 1.0;
    def.mode = FBF_MODE_LINEAR;
    def.fixed_stiffness = FBF_PAPER_FIXED_DIAGONAL;
    def.max_increments = FBF__DEFAULT_MAX_INCREMENTS;
    def.bc = FBF_BC_ELIMINATE; /* exact in any units; the paper's PENALTY on request */
    def.volume = FBF_VOLUME_EXACT;
    def.stepping = FBF_STEPPING_MIDPOINT;
    def.max_increment_displacement = 1.0;
    def.refactor_iterations = FBF_DEFAULT_REFACTOR_ITERATIONS;
    def.column_cache_bytes = FBF_DEFAULT_COLUMN_CACHE_BYTES;
    def.model = FBF_MODEL_FIBERS;
    def.elastic_modulus = 1.0;
    def.poisson_ratio = 0.5;
    return def;
}

fbf_status fbf_body_def_init(fbf_body_def *def, size_t size, int header_version)
{
    const fbf_body_def d = library_defaults();
    if (!def || size < DEF_MIN_SIZE) return FBF_E_INVALID_ARGUMENT;
    memcpy(def, &d, size < sizeof d ? size : sizeof d);
    if (size > sizeof d) memset((char *)def + sizeof d, 0, size - sizeof d); /* a newer host's */
    def->struct_size = size;
    def->header_version = header_version;
    return size <= sizeof d ? FBF_OK : FBF_E_INVALID_ARGUMENT;
}

/* The end of the last field of fbf_body_def in the header of each release, so that a def's
 * tail padding is never read as a field (sizeof can hold padding a later field may fill: 128
 * bytes for 124 of fields on 32-bit ARM). A release that appends fields adds a line. */
static size_t def_fields_end(int header_version)
{
    if (header_version < 300) /* 0.2.0, the first def that records its size */
        return offsetof(fbf_body_def, progress_user) + sizeof(void *);
    if (header_version < 400)
        return offsetof(fbf_body_def, max_increment_displacement) + sizeof(double); /* 0.3.0 */
    if (header_version < 600)
        return offsetof(fbf_body_def, column_cache_bytes) + sizeof(size_t); /* 0.4.0 */
    return offsetof(fbf_body_def, poisson_ratio) + sizeof(double); /* 0.6.0 */
}

/* The fields of fbf_body_def, where each starts and how long it is: a host's struct_size may end
 * between two fields (its header had fewer, or padding) but never inside one (half a pointer). */
#define DEF_FIELD(f) {#f, offsetof(fbf_body_def, f), sizeof(((fbf_body_def *)0)->f)}
static const struct def_field {
    const char *name;
    size_t offset, size;
} def_fields[] = {
    DEF_FIELD(struct_size),     DEF_FIELD(header_version),   DEF_FIELD(vertex_count),
    DEF_FIELD(positions),       DEF_FIELD(triangle_count),   DEF_FIELD(triangles),
    DEF_FIELD(young),           DEF_FIELD(surface_tension),  DEF_FIELD(density),
    DEF_FIELD(mode),            DEF_FIELD(allocator),        DEF_FIELD(young_law),
    DEF_FIELD(young_law_user),  DEF_FIELD(fixed_stiffness),  DEF_FIELD(solver),
    DEF_FIELD(bc),              DEF_FIELD(fiber_cutoff),     DEF_FIELD(cull_concave),
    DEF_FIELD(recull_each_step), DEF_FIELD(max_increments),  DEF_FIELD(progress),
    DEF_FIELD(progress_user),   DEF_FIELD(volume),           DEF_FIELD(stepping),
    DEF_FIELD(tolerance),       DEF_FIELD(max_increment_displacement),
    DEF_FIELD(refactor_iterations), DEF_FIELD(column_cache_bytes), DEF_FIELD(model),
    DEF_FIELD(elastic_modulus), DEF_FIELD(poisson_ratio),
};

/* The field a def of `size` bytes would end inside, or NULL. */
static const char *field_cut_by(size_t size)
{
    size_t k;
    for (k = 0; k < sizeof def_fields / sizeof def_fields[0]; k++)
        if (def_fields[k].offset < size && size < def_fields[k].offset + def_fields[k].size)
            return def_fields[k].name;
    return NULL;
}

static void version_text(int v, char *buf, size_t size)
{
    fbf__message(buf, size, "%d.%d.%d", v / 10000, v / 100 % 100, v % 100);
}

/* *out = the host's def as this library's: the fields past what the host's header has (its
 * struct_size, and the fields its header_version's def ends with) take their defaults. Refuses a
 * def that fbf_default_body_def did not make, or one from a newer header with more than this
 * library's fields (a larger struct_size, or fields in what is padding here). */
static fbf_status def_as_known(const fbf_body_def *def, fbf_body_def *out, char *err, size_t size)
{
    const size_t lib_end = def_fields_end(FBF_VERSION_NUMBER);
    size_t take = def->struct_size;
    char host[32], lib[32];
    if (def->struct_size < DEF_MIN_SIZE || def->struct_size > ((size_t)1 << 20)) {
        fbf__message(err, size, "def.struct_size = %lu: start from fbf_default_body_def()",
                     (unsigned long)def->struct_size);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (field_cut_by(def->struct_size)) {
        fbf__message(err, size, "def.struct_size = %lu ends inside the field %s: start from "
                     "fbf_default_body_def()", (unsigned long)def->struct_size,
                     field_cut_by(def->struct_size));
        return FBF_E_INVALID_ARGUMENT;
    }
    if (def->header_version <= FBF_VERSION_NUMBER && take > def_fields_end(def->header_version))
        take = def_fields_end(def->header_version); /* the rest is the host's padding */
    if (take > sizeof *out || (def->header_version > FBF_VERSION_NUMBER && take > lib_end)) {
        version_text(def->header_version, host, sizeof host);
        version_text(FBF_VERSION_NUMBER, lib, sizeof lib);
        fbf__message(err, size, "def is an fbf_body_def of %lu bytes from the fiberfluid %s "
                     "header; this library, fiberfluid %s, knows %lu bytes: link the library "
                     "of that header", (unsigned long)def->struct_size, host, lib,
                     (unsigned long)lib_end);
        return FBF_E_INVALID_ARGUMENT;
    }
    *out = library_defaults();
    memcpy(out, def, take);
    out->struct_size = def->struct_size;
    return FBF_OK;
}

double fbf_young_exponential(double young0, double strain, void *user)
{
    const double alpha = user ? *(const double *)user : 0.0;
    return young0 * exp(alpha * strain);
}

/* The step's scheme fields (docs/method.md, "Exact volume", "Stepping schemes"): volume and
 * stepping schemes, tolerance, displacement limit. */
static fbf_status check_stepping(const fbf_body_def *def, char *err, size_t size)
{
    if (def->volume != FBF_VOLUME_EXACT && def->volume != FBF_VOLUME_PAPER) {
        fbf__message(err, size, "volume %d is not an fbf_volume", (int)def->volume);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (def->stepping != FBF_STEPPING_MIDPOINT && def->stepping != FBF_STEPPING_EULER) {
        fbf__message(err, size, "stepping %d is not an fbf_stepping", (int)def->stepping);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (!(def->tolerance >= 0.0) || !fbf__is_finite(def->tolerance)) {
        fbf__message(err, size, "tolerance = %g: must be finite and >= 0 (0: the increments "
                     "as asked)", def->tolerance);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (def->refactor_iterations < 0) {
        fbf__message(err, size, "refactor_iterations = %d: must be >= 0 (0: refactor every "
                     "increment)", def->refactor_iterations);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (!(def->max_increment_displacement > 0.0)) {
        fbf__message(err, size, "max_increment_displacement = %g: must be > 0 (a fraction of "
                     "the body's extent; INFINITY for no limit)", def->max_increment_displacement);
        return FBF_E_INVALID_ARGUMENT;
    }
    return FBF_OK;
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
    if (def->max_increments < 1) {
        fbf__message(err, size, "max_increments = %d: must be >= 1", def->max_increments);
        return FBF_E_INVALID_ARGUMENT;
    }
    return check_stepping(def, err, size);
}

/* The model and what it reads (fiberfluid.h, fbf_model). The elastic model is linear
 * elasticity on the rest shape: linear mode, one dense system (docs/method.md, "The elastic
 * model"). */
static fbf_status check_model(const fbf_body_def *def, char *err, size_t size)
{
    if (def->model != FBF_MODEL_FIBERS && def->model != FBF_MODEL_ELASTIC) {
        fbf__message(err, size, "model %d is not an fbf_model", (int)def->model);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (def->model == FBF_MODEL_FIBERS) return FBF_OK;
    if (!fbf__is_finite(def->elastic_modulus) || !fbf__is_finite(def->poisson_ratio)) {
        fbf__message(err, size, "elastic_modulus or poisson_ratio is not finite");
        return FBF_E_NOT_FINITE;
    }
    if (!(def->elastic_modulus > 0.0)) {
        fbf__message(err, size, "elastic_modulus = %g: must be > 0", def->elastic_modulus);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (def->poisson_ratio != 0.5) {
        fbf__message(err, size, "poisson_ratio = %g: the elastic model takes 0.5 only (an "
                     "incompressible solid, where gravity is the hydrostatic pressure)",
                     def->poisson_ratio);
        return FBF_E_UNSUPPORTED;
    }
    if (def->mode != FBF_MODE_LINEAR || def->young_law) {
        fbf__message(err, size, "the elastic model is linear elasticity: FBF_MODE_LINEAR, no "
                     "young_law");
        return FBF_E_UNSUPPORTED;
    }
    if (def->solver != FBF_SOLVER_AUTO && def->solver != FBF_SOLVER_DENSE_LU) {
        fbf__message(err, size, "the elastic model's matrix is dense and couples the axes: "
                     "FBF_SOLVER_AUTO or FBF_SOLVER_DENSE_LU");
        return FBF_E_UNSUPPORTED;
    }
    if (def->fiber_cutoff != 0.0) {
        fbf__message(err, size, "fiber_cutoff is the fiber model's (the elastic model has no "
                     "fibers)");
        return FBF_E_UNSUPPORTED;
    }
    return FBF_OK;
}

static fbf_status check_def(const fbf_body_def *def, char *err, size_t size)
{
    fbf__mesh_view m;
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
        if (st == FBF_OK) st = check_model(def, err, size);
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
    for (d = 0; d < 3; d++) b->start[d] = doubles(b, N + 1, &ok);
    b->predictor = doubles(b, 3 * N + 2, &ok);
    b->rhs = doubles(b, 3 * N + 2, &ok);
    b->row = doubles(b, 3 * (size_t)N + 1, &ok); /* the elastic model's rows span 3N */
    b->now.reaction = doubles(b, 3 * N, &ok);
    b->now.reaction_loads = doubles(b, 3 * N, &ok);
    b->now.reaction_base = doubles(b, 3 * N, &ok);
    b->now.force.target = doubles(b, 3 * N, &ok);
    b->now.force.applied = doubles(b, 3 * N, &ok);
    b->now.shift.target = doubles(b, 3 * N, &ok);
    b->now.shift.applied = doubles(b, 3 * N, &ok);
    b->delta = doubles(b, 3 * N + 2, &ok);
    if (!(b->loaded = fbf__calloc(&b->allocator, N, sizeof *b->loaded))) ok = 0;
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
    b->frame.stale_geometry = 0;
    return st;
}

fbf_status fbf__body_cull(fbf_body *b, char *err, size_t size)
{
    fbf_status st;
    int i;
    for (i = 0; i < b->N; i++) {
        b->xyz[3 * i] = b->p.X[i + 1];
        b->xyz[3 * i + 1] = b->p.Y[i + 1];
        b->xyz[3 * i + 2] = b->p.Z[i + 1];
    }
    st = fbf__cull_fibers(b->N, b->xyz, b->p.NFaces, b->model->triangles, &b->allocator, 0,
                          b->kept, &b->now.kept_pairs);
    if (st != FBF_OK) {
        fbf__message(err, size, "%s while culling the fibers that leave the surface",
                     fbf_status_string(st));
        return st;
    }
    return fbf__count_connections(&b->p, err, size);
}

/* Culling: the rest shape's kept fibers are the model's (culled here when the model is new);
 * a body that culls again every increment keeps its own set, the state's. */
static fbf_status setup_culling(const fbf_body_def *def, fbf_body *b, int new_model, char *err,
                                size_t size)
{
    fbf__model *m = b->model;
    const size_t bytes = fbf__cull_bitset_bytes(b->N);
    fbf_status st;
    b->recull = def->recull_each_step && def->mode == FBF_MODE_NONLINEAR;
    if ((new_model && !(m->kept = fbf__calloc(&b->allocator, bytes, 1))) ||
        ((new_model || b->recull) &&
         !(b->xyz = fbf__calloc(&b->allocator, 3 * (size_t)b->N, sizeof(double)))) ||
        (b->recull && !(b->kept = fbf__calloc(&b->allocator, bytes, 1)))) {
        fbf__message(err, size, "out of memory for the culling's fiber set");
        return FBF_E_NOMEM;
    }
    if (new_model) { /* fbf__body_cull culls the shape now, the rest shape, into b->kept */
        unsigned char *own = b->kept;
        b->kept = m->kept;
        b->p.Kept = m->kept;
        st = fbf__body_cull(b, err, size);
        m->kept_pairs = b->now.kept_pairs;
        b->kept = own;
        if (st != FBF_OK) return st;
    }
    b->now.kept_pairs = m->kept_pairs;
    if (!b->recull) {
        b->p.Kept = m->kept;
        return new_model ? FBF_OK : fbf__count_connections(&b->p, err, size);
    }
    memcpy(b->kept, m->kept, bytes); /* only a re-culled set changes in a step: the state's */
    b->p.Kept = b->now.kept = b->kept;
    return fbf__count_connections(&b->p, err, size);
}

/* The bounding-box diagonal of the rest shape: the length scale of the step's limits. */
static double rest_extent(const fbf__model *m)
{
    double lo[3], hi[3], e2 = 0.0;
    int i, d;
    for (d = 0; d < 3; d++) lo[d] = hi[d] = m->rest[d][1];
    for (d = 0; d < 3; d++)
        for (i = 2; i <= m->N; i++) {
            if (m->rest[d][i] < lo[d]) lo[d] = m->rest[d][i];
            if (m->rest[d][i] > hi[d]) hi[d] = m->rest[d][i];
        }
    for (d = 0; d < 3; d++) e2 += (hi[d] - lo[d]) * (hi[d] - lo[d]);
    return sqrt(e2);
}

/* What the step checks an increment against (docs/method.md, "Stepping schemes"): the face
 * neighbours, the start-of-increment normals, the extent, the rest volume. */
static fbf_status setup_step_checks(fbf_body *b, const fbf_body_def *def, int new_model,
                                    char *err, size_t size)
{
    const size_t F = (size_t)b->p.NFaces;
    fbf__model *m = b->model;
    fbf_status st = new_model ? fbf__face_neighbours(&b->p, &b->allocator, &m->face_neighbours)
                              : FBF_OK;
    int ok = 1, d;
    for (d = 0; d < 3; d++) b->start_normals[d] = doubles(b, F + 1, &ok);
    b->now.F = (int)F;
    b->now.winding = fbf__calloc(&b->allocator, 3 * F, 1);
    b->next_winding = fbf__calloc(&b->allocator, 3 * F, 1);
    if (!b->now.winding || !b->next_winding) ok = 0;
    if (st == FBF_OK && !ok) st = FBF_E_NOMEM;
    if (st != FBF_OK) {
        fbf__message(err, size, "%s while finding the faces' neighbours", fbf_status_string(st));
        return st;
    }
    if (new_model) {
        m->extent = rest_extent(m);
        const double *S[3] = {b->p.PerpendicularVertexX, b->p.PerpendicularVertexY,
                              b->p.PerpendicularVertexZ};
        m->volume = fbf__paper_volume(&b->p); /* of the rest shape, in p now */
        for (d = 0; d < 3; d++)
            memcpy(m->rest_S[d], S[d], ((size_t)m->N + 1) * sizeof(double));
    }
    b->extent = m->extent;
    b->max_move = def->max_increment_displacement * b->extent; /* INFINITY stays INFINITY */
    b->now.volume.target = b->now.volume.applied = m->volume;
    return FBF_OK;
}

/* The elastic model's stiffness of the rest shape, into the model (src/elastic.h). */
static fbf_status setup_elastic(fbf_body *b, const fbf_body_def *def, char *err, size_t size)
{
    fbf__model *m = b->model;
    double *xyz = fbf__calloc(&b->allocator, 3 * (size_t)b->N, sizeof *xyz);
    fbf_status st = FBF_E_NOMEM;
    int i, d;
    if (xyz) {
        for (i = 0; i < b->N; i++)
            for (d = 0; d < 3; d++) xyz[3 * i + d] = m->rest[d][i + 1];
        st = fbf__elastic_stiffness(b->N, xyz, m->F, m->triangles, def->elastic_modulus,
                                    def->poisson_ratio, &b->allocator, &m->elastic_K,
                                    &m->elastic);
        fbf__free(&b->allocator, xyz);
    }
    if (st != FBF_OK)
        fbf__message(err, size, "%s while making the elastic model's boundary-element stiffness "
                     "(%d vertices: %.0f MB)", fbf_status_string(st), b->N,
                     3.0 * 9.0 * 8.0 * (double)b->N * (double)b->N / 1e6);
    return st;
}

/* The paper's arrays of the model's rest shape and triangles. */
static fbf_status paper_of_model(fbf_body *b)
{
    const fbf__model *m = b->model;
    fbf_status st = fbf_paper_init(&b->p, 3, m->N, m->F, &b->allocator);
    int i, c;
    if (st != FBF_OK) return st;
    for (i = 1; i <= m->N; i++) {
        b->p.X[i] = m->rest[0][i];
        b->p.Y[i] = m->rest[1][i];
        b->p.Z[i] = m->rest[2][i];
    }
    for (i = 0; i < m->F; i++)
        for (c = 0; c < 3; c++) b->p.V[c + 1][i + 1] = m->triangles[3 * i + c] + 1;
    return FBF_OK;
}

/* The body's state and the paper's arrays for the rest shape, of the model `shared` (a copy's,
 * made from the original's: nothing of it is made again) or of a new one made of def (which
 * then holds the positions and triangles). The step that fails writes what failed into err. */
static fbf_status build(const fbf_body_def *def, fbf__model *shared, fbf_body *b, char *err,
                        size_t size)
{
    const int new_model = shared == NULL;
    fbf_status st;
    int d;
    if ((st = allocate_state(b)) == FBF_OK)
        st = shared ? FBF_OK : fbf__model_new(def, &b->allocator, &b->model);
    if (st == FBF_OK && shared) b->model = fbf__model_share(shared);
    if (st == FBF_OK) st = paper_of_model(b);
    if (st != FBF_OK) {
        fbf__message(err, size, "%s while allocating the body's arrays", fbf_status_string(st));
        return st;
    }
    for (d = 0; d < 3; d++) b->rest[d] = b->model->rest[d]; /* read-only (swap_rest moves the
                                                                pointers only) */
    b->force_pending = FBF__FORCES_SETTLED; /* no load yet */
    b->now.shape[0] = b->p.X; /* the live state's shape is the paper's (state.h) */
    b->now.shape[1] = b->p.Y;
    b->now.shape[2] = b->p.Z;
    set_paper_constants(b, def);
    if (def->fiber_cutoff > 0.0 && (st = fbf__count_connections(&b->p, err, size)) != FBF_OK)
        return st;
    if (def->model == FBF_MODEL_FIBERS && def->cull_concave &&
        (st = setup_culling(def, b, new_model, err, size)) != FBF_OK)
        return st; /* the elastic model has no fibers to cull */
    if (def->model == FBF_MODEL_ELASTIC && new_model &&
        (st = setup_elastic(b, def, err, size)) != FBF_OK)
        return st;
    if ((st = fbf__rest_geometry(&b->p, err, size)) != FBF_OK) return st;
    if ((st = setup_step_checks(b, def, new_model, err, size)) != FBF_OK) return st;
    b->now.recull = b->recull;
    if ((st = fbf__state_reserve_like(&b->saved, &b->now, &b->allocator)) != FBF_OK)
        fbf__message(err, size, "out of memory for the step's snapshot");
    return st;
}

/* The step's units' view of the body (step_ctx.h): pointers into it, made once. */
static void bind_ctx(fbf_body *b)
{
    fbf__step_ctx *c = &b->ctx;
    c->N = b->N;
    c->mode = b->mode;
    c->extent = b->extent;
    c->p = &b->p;
    c->sys = &b->sys;
    c->columns = &b->columns;
    c->constraints = &b->constraints;
    c->contact = &b->contact;
    c->vol = &b->vol;
    c->now = &b->now;
    c->allocator = &b->allocator;
    c->pin = b->pin;
    c->start = b->start;
    c->rest = b->rest;
    c->rhs = b->rhs;
    c->predictor = b->predictor;
    c->row = b->row;
    c->error = b->error;
    c->error_size = sizeof b->error;
}

fbf_status fbf_body_create_ex(const fbf_body_def *host_def, fbf_body **out, char *error,
                              size_t error_size)
{
    fbf_body_def known;
    const fbf_body_def *def = &known;
    fbf_status st;
    fbf__message(error, error_size, "%s", "");
    if (!out) {
        fbf__message(error, error_size, "out is NULL");
        return FBF_E_INVALID_ARGUMENT;
    }
    *out = NULL;
    if (!host_def) {
        fbf__message(error, error_size, "def is NULL");
        return FBF_E_INVALID_ARGUMENT;
    }
    if ((st = def_as_known(host_def, &known, error, error_size)) != FBF_OK) return st;
    return fbf__body_create_known(def, out, error, error_size);
}

fbf_status fbf__body_def_known(const fbf_body_def *host_def, fbf_body_def *known, char *error,
                               size_t error_size)
{
    return def_as_known(host_def, known, error, error_size);
}

fbf_status fbf__body_create_known(const fbf_body_def *def, fbf_body **out, char *error,
                                  size_t error_size)
{
    fbf_status st;
    if ((st = check_def(def, error, error_size)) != FBF_OK) {
        if (st == FBF_E_NOMEM)
            fbf__message(error, error_size, "out of memory while validating the mesh");
        return st;
    }
    return fbf__body_new(def, NULL, out, error, error_size);
}

fbf_status fbf__body_new(const fbf_body_def *def, fbf__model *shared, fbf_body **out,
                         char *error, size_t error_size)
{
    fbf_allocator a = fbf__allocator_or_default(def->allocator);
    fbf_body *b = fbf__calloc(&a, 1, sizeof *b);
    fbf_status st;
    *out = NULL;
    if (!b) {
        fbf__message(error, error_size, "out of memory for the body");
        return FBF_E_NOMEM;
    }
    b->allocator = a;
    b->N = b->now.N = def->vertex_count;
    b->mode = def->mode;
    b->now.nonlinear = def->mode == FBF_MODE_NONLINEAR;
    b->now.density.target = b->now.density.applied = def->density;
    b->max_increments = def->max_increments;
    b->volume = def->volume;
    b->stepping = def->stepping;
    b->tolerance = def->tolerance;
    b->refactor_iterations = b->sys.refactor_iterations = def->refactor_iterations;
    b->columns.cap = def->column_cache_bytes;
    b->progress = def->progress;
    b->progress_user = def->progress_user;
    if ((st = build(def, shared, b, error, error_size)) != FBF_OK) {
        fbf_body_destroy(b);
        return st;
    }
    bind_ctx(b);
    if ((st = fbf__system_choose(&b->sys, &b->p, &b->allocator,
                                 b->model->elastic_K ? FBF_SOLVER_DENSE_LU : def->solver, def->bc,
                                 error, error_size)) != FBF_OK) {
        fbf_body_destroy(b);
        return st;
    }
    b->sys.elastic_K = b->model->elastic_K;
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
    if (b->busy) { /* from one of its callbacks: the call that runs them uses it (no effect) */
        (void)fbf__body_refuse_busy(b, "fbf_body_destroy");
        return;
    }
    a = b->allocator;
    fbf__system_free(&b->sys);
    fbf__columns_free(&b->columns, &a);
    fbf__constraints_free(&b->constraints, &a);
    fbf_paper_free(&b->p);
    for (d = 0; d < 3; d++) {
        fbf__free(&a, b->start[d]);
        fbf__free(&a, b->start_normals[d]);
    }
    fbf__free(&a, b->next_winding);
    fbf__free(&a, b->predictor);
    fbf__free(&a, b->loaded);
    for (d = 0; d < 3; d++) fbf__free(&a, b->vol.wgrad[d]);
    fbf__free(&a, b->rhs);
    fbf__free(&a, b->row);
    fbf__body_free_tools(b);
    fbf__body_free_grabs(b);
    fbf__frame_free(b);
    fbf__free(&a, b->readouts.reactions);
    fbf__state_free(&b->now, &a);
    fbf__state_free(&b->saved, &a);
    fbf__free(&a, b->delta);
    fbf__free(&a, b->kept);
    fbf__model_release(b->model);
    fbf__free(&a, b->xyz);
    fbf__free(&a, b);
}

fbf_status fbf__body_refuse_busy(fbf_body *b, const char *call)
{
    return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "%s called from inside one of the body's "
                          "callbacks (progress, a support function, the strain law): it would "
                          "change the body under the call that runs them; call it after that "
                          "call returns", call);
}

fbf_status fbf__body_fail(fbf_body *b, fbf_status st, const char *format, ...)
{
    va_list ap;
    va_start(ap, format);
    fbf__vmessage(b->error, sizeof b->error, format, ap);
    va_end(ap);
    return st;
}

fbf_status fbf_body_set_acceleration(fbf_body *b, const double a[3])
{
    int k;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_set_acceleration");
    if (!a) return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "acceleration is NULL");
    if ((k = fbf__non_finite_component(a)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "acceleration %c = %g is not finite",
                              "xyz"[k], a[k]);
    memcpy(b->now.accel.target, a, sizeof b->now.accel.target);
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_set_displacement(fbf_body *b, int vertex, const double d[3])
{
    int k;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_set_displacement");
    if (!fbf__body_vertex_ok(b, vertex))
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "vertex %d is out of range (0..%d)", vertex,
                    b->N - 1);
    if (!d) return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "displacement is NULL for vertex %d", vertex);
    if (fbf__body_refuse_grabbed(b, vertex, -1, "set_displacement") != FBF_OK)
        return FBF_E_INVALID_ARGUMENT;
    if ((k = fbf__non_finite_component(d)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "displacement of vertex %d: %c = %g is not finite",
                    vertex, "xyz"[k], d[k]);
    for (k = 0; k < 3; k++)
        if (d[k] != 0.0 && b->p.Fixed[vertex + 1 + k * b->N] != 1)
            return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "prescribed displacement in %c on vertex %d, "
                        "whose %c axis is not fixed", "xyz"[k], vertex, "xyz"[k]);
    memcpy(b->now.shift.target + 3 * vertex, d, 3 * sizeof *d);
    if (d[0] != 0.0 || d[1] != 0.0 || d[2] != 0.0) b->now.shifts_set = 1;
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_reset(fbf_body *b)
{
    int i;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_reset");
    for (i = 1; i <= b->N; i++) {
        b->p.X[i] = b->rest[0][i];
        b->p.Y[i] = b->rest[1][i];
        b->p.Z[i] = b->rest[2][i];
    }
    fbf__state_reset(&b->now); /* loads, targets, reactions, contact forces */
    b->force_pending = FBF__FORCES_SETTLED;
    b->now.density.applied = b->now.density.target; /* no hydrostatic load: any density is exact */
    b->now.volume.target = b->now.volume.applied = b->model->volume;
    /* forces_set and shifts_set stay: the last increment's values may still be in p.Force and
     * delta, and the steps only skip those loops while nothing was ever set */
    if (b->now.contact_force) { /* the tools stay where they are; their forces go */
        for (i = 0; i < b->tool_slots; i++)
            memset(&b->now.tool[i].contact, 0, sizeof b->now.tool[i].contact);
    }
    b->error[0] = '\0';
    fbf__frame_forget(b);
    return fbf__body_geometry(b); /* the rest shape passed it at create */
}

int fbf_body_vertex_count(const fbf_body *b) { return b ? b->N : 0; }

long long fbf_body_fiber_count(const fbf_body *b)
{
    long long twice = 0;
    int i;
    if (!b || b->model->elastic_K) return 0; /* the elastic model has no fibers */
    if (b->p.Kept) return b->now.kept_pairs;
    if (!b->p.Connections) return (long long)b->N * (b->N - 1) / 2;
    for (i = 1; i <= b->N; i++) twice += b->p.Connections[i];
    return twice / 2;
}

uint64_t fbf_body_state_hash(const fbf_body *b) { return b ? fbf__state_hash(&b->now) : 0; }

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
    /* a drag frame leaves the geometry to its first reader (a cache: see fiberfluid.h) */
    if (b && fbf__body_fresh_geometry((fbf_body *)(void *)b) != FBF_OK) return FBF_E_BAD_MESH;
    double *const axes[3] = {b ? b->p.PerpendicularVertexX : NULL,
                             b ? b->p.PerpendicularVertexY : NULL,
                             b ? b->p.PerpendicularVertexZ : NULL};
    if (!b || !xyz) return FBF_E_INVALID_ARGUMENT;
    interleave(b, axes, xyz);
    return FBF_OK;
}

double fbf_body_pressure(const fbf_body *b) { return b ? b->now.pressure : NAN; }

double fbf_body_volume(const fbf_body *b) { return b ? fbf__paper_volume(&b->p) : NAN; }

double fbf_body_rest_volume(const fbf_body *b) { return b ? b->model->volume : NAN; }

fbf_status fbf_body_set_volume(fbf_body *b, double volume)
{
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_set_volume");
    if (!fbf__is_finite(volume))
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "volume = %g is not finite", volume);
    if (!(volume > 0.0))
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "volume = %g: must be > 0", volume);
    b->now.volume.target = volume;
    b->error[0] = '\0';
    return FBF_OK;
}

const char *fbf_body_last_error(const fbf_body *b)
{
    return b ? b->error : "body is NULL";
}

/* Linear mode's reactions into the cache, when it is not of the state now: K u of the rest
 * matrix at the fixed axes (O(fixed axes x N)), once per change of the state. */
static fbf_status fill_reactions(fbf_body *b)
{
    fbf__readouts *r = &b->readouts;
    fbf_status st;
    if (r->reactions_of == r->version + 1) return FBF_OK;
    if (!r->reactions &&
        !(r->reactions = fbf__calloc(&b->allocator, 3 * (size_t)b->N, sizeof *r->reactions)))
        return FBF_E_NOMEM;
    if ((st = fbf__reactions_linear(fbf__body_ctx(b), r->reactions)) != FBF_OK) return st;
    r->reactions_of = r->version + 1;
    return FBF_OK;
}

fbf_status fbf_body_get_reactions(const fbf_body *cb, double *xyz)
{
    fbf_body *b = (fbf_body *)(void *)cb; /* the first read after a change fills the cache */
    const size_t bytes = 3 * (size_t)(b ? b->N : 0) * sizeof *xyz;
    fbf_status st;
    if (!b || !xyz) return FBF_E_INVALID_ARGUMENT;
    if (b->busy) /* linear mode's reactions use the step's scratch */
        return fbf__body_refuse_busy(b, "fbf_body_get_reactions");
    if (b->mode != FBF_MODE_LINEAR) {
        memcpy(xyz, b->now.reaction, bytes);
        return FBF_OK;
    }
    st = fill_reactions(b);
    if (st == FBF_E_NOMEM) /* no room for the cache: this read's own */
        return fbf__reactions_linear(fbf__body_ctx(b), xyz);
    if (st == FBF_OK) memcpy(xyz, b->readouts.reactions, bytes);
    return st;
}

fbf_status fbf_body_get_stats_sized(const fbf_body *b, fbf_step_stats *out, size_t size)
{
    if (!b || !out || size == 0) return FBF_E_INVALID_ARGUMENT;
    if (size > sizeof b->now.stats) memset((char *)out + sizeof b->now.stats, 0, size - sizeof b->now.stats);
    memcpy(out, &b->now.stats, size < sizeof b->now.stats ? size : sizeof b->now.stats);
    return FBF_OK;
}

fbf_status fbf_body_get_timings_sized(const fbf_body *b, fbf_timings *out, size_t size)
{
    if (!b || !out || size == 0) return FBF_E_INVALID_ARGUMENT;
    if (size > sizeof b->timings) memset((char *)out + sizeof b->timings, 0,
                                         size - sizeof b->timings);
    memcpy(out, &b->timings, size < sizeof b->timings ? size : sizeof b->timings);
    return FBF_OK;
}
