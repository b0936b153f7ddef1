/* Engine-side mesh input and output (fiberfluid.h): a body from float positions and uint32
 * triangles with strides, and the area-weighted vertex normals of the current shape. */
#include "body.h"

#include "common.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* FBF_OK when the stride (bytes) holds three elements of elem bytes and keeps them aligned. */
static fbf_status check_stride(const char *what, size_t stride, size_t elem, char *err,
                               size_t size)
{
    if (stride < 3 * elem || stride % elem != 0) {
        fbf__message(err, size, "%s stride %lu: must be at least %lu (packed) and a multiple of %lu",
                     what, (unsigned long)stride, (unsigned long)(3 * elem), (unsigned long)elem);
        return FBF_E_INVALID_ARGUMENT;
    }
    return FBF_OK;
}

/* FBF_OK when count elements of stride bytes from p fit in the address space (an absurd
 * stride times the count would wrap the pointer). */
static fbf_status check_span(const char *what, const void *p, size_t stride, int count,
                             size_t elem, char *err, size_t size)
{
    const size_t last = (size_t)(count - 1);
    if (last > (SIZE_MAX - 3 * elem) / stride ||
        (uintptr_t)p > UINTPTR_MAX - (last * stride + 3 * elem)) {
        fbf__message(err, size, "%s stride %lu: %d of them do not fit in memory", what,
                     (unsigned long)stride, count);
        return FBF_E_INVALID_ARGUMENT;
    }
    return FBF_OK;
}

static fbf_status check_input(const fbf_body_def *def, const float *xyz, size_t vertex_stride,
                              const uint32_t *tri, size_t triangle_stride, char *err, size_t size)
{
    fbf_status st;
    if (def->positions || def->triangles) {
        fbf__message(err, size, "def->positions and def->triangles must be NULL: the mesh is the "
                     "xyz and triangles arguments");
        return FBF_E_INVALID_ARGUMENT;
    }
    if (!xyz || !tri) {
        fbf__message(err, size, "%s is NULL", xyz ? "triangles" : "xyz");
        return FBF_E_INVALID_ARGUMENT;
    }
    if ((uintptr_t)(const void *)xyz % sizeof(float) != 0 ||
        (uintptr_t)(const void *)tri % sizeof(uint32_t) != 0) {
        fbf__message(err, size, "%s is not aligned for its type",
                     (uintptr_t)(const void *)xyz % sizeof(float) ? "xyz" : "triangles");
        return FBF_E_INVALID_ARGUMENT;
    }
    if ((st = check_stride("vertex", vertex_stride, sizeof(float), err, size)) != FBF_OK) return st;
    if ((st = check_stride("triangle", triangle_stride, sizeof(uint32_t), err, size)) != FBF_OK)
        return st;
    if (def->vertex_count < 4 || def->triangle_count < 4 ||
        def->vertex_count > (0x7fffffff - 1) / 3 - 1 || def->triangle_count > 0x7fffffff / 3) {
        fbf__message(err, size, "need vertex_count >= 4 and triangle_count >= 4, within int "
                     "indices (got %d and %d)", def->vertex_count, def->triangle_count);
        return FBF_E_INVALID_ARGUMENT;
    }
    if ((st = check_span("vertex", xyz, vertex_stride, def->vertex_count, sizeof(float), err,
                         size)) != FBF_OK)
        return st;
    return check_span("triangle", tri, triangle_stride, def->triangle_count, sizeof(uint32_t),
                      err, size);
}

/* The input's vertices as interleaved doubles (float to double is exact). */
static fbf_status read_positions(const float *xyz, size_t stride, int n, double *out, char *err,
                                 size_t size)
{
    int i, d;
    for (i = 0; i < n; i++) {
        const float *p = (const float *)(const void *)((const char *)xyz + (size_t)i * stride);
        for (d = 0; d < 3; d++) {
            if (!isfinite(p[d])) {
                fbf__message(err, size, "vertex %d: coordinate %d is not finite", i, d);
                return FBF_E_NOT_FINITE;
            }
            out[3 * i + d] = (double)p[d];
        }
    }
    return FBF_OK;
}

/* The input's triangles as ints; an index >= n (any above INT_MAX among them) is refused here,
 * before it could wrap. */
static fbf_status read_triangles(const uint32_t *tri, size_t stride, int count, int n, int *out,
                                 char *err, size_t size)
{
    int t, c;
    for (t = 0; t < count; t++) {
        const uint32_t *v =
            (const uint32_t *)(const void *)((const char *)tri + (size_t)t * stride);
        for (c = 0; c < 3; c++) {
            if (v[c] >= (uint32_t)n) {
                fbf__message(err, size, "triangle %d: vertex index %lu is out of range 0..%d", t,
                             (unsigned long)v[c], n - 1);
                return FBF_E_BAD_MESH;
            }
            out[3 * t + c] = (int)v[c];
        }
    }
    return FBF_OK;
}

fbf_status fbf_body_create_from_float(const fbf_body_def *host_def, const float *xyz,
                                      size_t vertex_stride, const uint32_t *triangles,
                                      size_t triangle_stride, fbf_body **out, char *error,
                                      size_t error_size)
{
    fbf_body_def def;
    fbf_allocator a;
    double *positions;
    int *tri;
    fbf_status st;
    fbf__message(error, error_size, "%s", "");
    if (!out || !host_def) {
        fbf__message(error, error_size, "%s is NULL", out ? "def" : "out");
        if (out) *out = NULL;
        return FBF_E_INVALID_ARGUMENT;
    }
    *out = NULL;
    if ((st = fbf__body_def_known(host_def, &def, error, error_size)) != FBF_OK) return st;
    if ((st = check_input(&def, xyz, vertex_stride, triangles, triangle_stride, error,
                          error_size)) != FBF_OK)
        return st;
    a = fbf__allocator_or_default(def.allocator);
    positions = fbf__calloc(&a, 3 * (size_t)def.vertex_count, sizeof *positions);
    tri = fbf__calloc(&a, 3 * (size_t)def.triangle_count, sizeof *tri);
    if (!positions || !tri) {
        fbf__message(error, error_size, "out of memory while reading the mesh");
        st = FBF_E_NOMEM;
    } else if ((st = read_positions(xyz, vertex_stride, def.vertex_count, positions, error,
                                    error_size)) == FBF_OK &&
               (st = read_triangles(triangles, triangle_stride, def.triangle_count,
                                    def.vertex_count, tri, error, error_size)) == FBF_OK) {
        def.positions = positions;
        def.triangles = tri;
        st = fbf__body_create_known(&def, out, error, error_size);
    }
    fbf__free(&a, positions);
    fbf__free(&a, tri);
    return st;
}

/* Adds triangle (a, b, c)'s (b - a) x (c - a) to each of its corners' sums. */
static void add_face(const fbf_body *b, const int *v, double *sum)
{
    const double *X = b->p.X, *Y = b->p.Y, *Z = b->p.Z;
    const int i = v[0] + 1, j = v[1] + 1, k = v[2] + 1; /* the paper's arrays are 1-based */
    const double e1[3] = {X[j] - X[i], Y[j] - Y[i], Z[j] - Z[i]};
    const double e2[3] = {X[k] - X[i], Y[k] - Y[i], Z[k] - Z[i]};
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0]};
    int c, d;
    for (c = 0; c < 3; c++)
        for (d = 0; d < 3; d++) sum[3 * v[c] + d] += n[d];
}

fbf_status fbf_body_get_normals(const fbf_body *b, double *xyz)
{
    int t, i;
    if (!b || !xyz) return FBF_E_INVALID_ARGUMENT;
    memset(xyz, 0, 3 * (size_t)b->N * sizeof *xyz);
    for (t = 0; t < b->model->F; t++) add_face(b, b->model->triangles + 3 * t, xyz);
    for (i = 0; i < b->N; i++) {
        double *n = xyz + 3 * i;
        const double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len > 0.0) {
            n[0] /= len;
            n[1] /= len;
            n[2] /= len;
        }
    }
    return FBF_OK;
}

/* The double normals rounded to float: a scratch of 3 N doubles through the body's allocator
 * (FBF_E_NOMEM when it fails), so both versions agree to the float's rounding. */
fbf_status fbf_body_get_normals_f(const fbf_body *b, float *xyz)
{
    double *n;
    size_t k;
    if (!b || !xyz) return FBF_E_INVALID_ARGUMENT;
    if (!(n = fbf__calloc(&b->allocator, 3 * (size_t)b->N, sizeof *n))) return FBF_E_NOMEM;
    (void)fbf_body_get_normals(b, n);
    for (k = 0; k < 3 * (size_t)b->N; k++) xyz[k] = (float)n[k];
    fbf__free(&b->allocator, n);
    return FBF_OK;
}
