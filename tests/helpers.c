#include "helpers.h"

#include "fiberfluid/paper.h"

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Each block carries its size in a header so that frees can be counted. */
typedef union header { size_t size; long double align; } header;

static void *counting_alloc(size_t size, void *user)
{
    test_alloc *s = user;
    header *h;
    s->calls++;
    if (s->fail_at > 0 && s->calls == s->fail_at) return NULL;
    h = malloc(sizeof *h + size);
    if (!h) return NULL;
    h->size = size;
    s->live++;
    s->live_bytes += size;
    if (s->live_bytes > s->peak_bytes) s->peak_bytes = s->live_bytes;
    return h + 1;
}

static void counting_free(void *ptr, void *user)
{
    test_alloc *s = user;
    header *h;
    if (!ptr) return;
    h = (header *)ptr - 1;
    s->live--;
    s->live_bytes -= h->size;
    free(h);
}

fbf_allocator test_allocator(test_alloc *state)
{
    fbf_allocator a;
    a.alloc = counting_alloc;
    a.free = counting_free;
    a.user = state;
    return a;
}

long for_each_failing_allocation(test_alloc_case_fn run, void *ctx, long max_calls)
{
    test_alloc state;
    const fbf_allocator a = test_allocator(&state);
    fbf_status st;
    long k, calls;

    memset(&state, 0, sizeof state);
    st = run(&a, &state, ctx);
    ck_assert_msg(st == FBF_OK, "no allocation failing: status %d", (int)st);
    ck_assert_msg(state.live == 0 && state.live_bytes == 0,
                  "no allocation failing: %ld blocks (%lu bytes) leaked", state.live,
                  (unsigned long)state.live_bytes);
    calls = state.calls;
    ck_assert_msg(calls <= max_calls, "%ld allocations, more than %ld", calls, max_calls);
    for (k = 1; k <= calls; k++) {
        memset(&state, 0, sizeof state);
        state.fail_at = k;
        st = run(&a, &state, ctx);
        ck_assert_msg(state.calls >= k, "allocation %ld of %ld failing: only %ld asked for", k,
                      calls, state.calls);
        ck_assert_msg(st == FBF_E_NOMEM, "allocation %ld of %ld failing: status %d", k, calls,
                      (int)st);
        ck_assert_msg(state.live == 0 && state.live_bytes == 0,
                      "allocation %ld of %ld failing: %ld blocks (%lu bytes) leaked", k, calls,
                      state.live, (unsigned long)state.live_bytes);
    }
    return calls;
}

fbf_status test_matrix_alloc_case(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    const test_matrix_case *c = ctx;
    double **m = c->alloc(c->n, a);
    const fbf_status st = m ? FBF_OK : FBF_E_NOMEM;
    (void)state;
    fbf_matrix_free(m, a);
    return st;
}

const char *test_mesh_path(const char *name, char *buf, size_t size)
{
    const char *dir = getenv("FBF_MESHES");
    snprintf(buf, size, "%s/%s", dir && *dir ? dir : "../shared/meshes", name);
    return buf;
}

fbf_mesh test_load_mesh(const char *name)
{
    char path[512], err[FBF_ERROR_SIZE];
    fbf_mesh m;
    const fbf_status st = fbf_mesh_load_obj(test_mesh_path(name, path, sizeof path), NULL, &m, err,
                                            sizeof err);
    ck_assert_msg(st == FBF_OK, "%s: %s", path, err);
    return m;
}

fbf_body_def test_def_for_mesh(const fbf_mesh *m)
{
    fbf_body_def def = fbf_default_body_def();
    def.vertex_count = m->vertex_count;
    def.positions = m->positions;
    def.triangle_count = m->triangle_count;
    def.triangles = m->triangles;
    return def;
}

fbf_body_def test_sphere_def(const fbf_mesh *m, fbf_mode mode)
{
    fbf_body_def def = test_def_for_mesh(m);
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 3.0;
    def.mode = mode;
    return def;
}

void test_paper_scheme(fbf_body_def *def)
{
    def->volume = FBF_VOLUME_PAPER;
    def->stepping = FBF_STEPPING_EULER;
    def->bc = FBF_BC_PENALTY;
    def->refactor_iterations = 0; /* nonlinear: a factorization per increment, as the paper */
}

fbf_step_stats test_stats(const fbf_body *b)
{
    fbf_step_stats s;
    ck_assert_int_eq(fbf_body_get_stats(b, &s), FBF_OK);
    return s;
}

fbf_status test_fix_z_at_least(fbf_body *b, const fbf_mesh *m, double zmin)
{
    fbf_status st = FBF_OK;
    int i;
    for (i = 0; i < m->vertex_count && st == FBF_OK; i++)
        if (m->positions[3 * i + 2] >= zmin) st = fbf_body_fix(b, i, FBF_AXIS_ALL);
    return st;
}

double *test_positions(const fbf_body *b)
{
    double *x = malloc(3 * (size_t)fbf_body_get_vertex_count(b) * sizeof *x);
    ck_assert_ptr_nonnull(x);
    ck_assert_int_eq(fbf_body_get_positions(b, x), FBF_OK);
    return x;
}

double test_max_diff(const double *x, const double *y, int n)
{
    double m = 0.0;
    int i;
    for (i = 0; i < n; i++) m = fmax(m, fabs(x[i] - y[i]));
    return m;
}

double test_uniform(unsigned long long *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return (double)(*s >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

double **test_new_matrix(int n)
{
    double **a = fbf_matrix_alloc(n, NULL);
    ck_assert_ptr_nonnull(a);
    return a;
}

double *test_new_vector(int n)
{
    double *v = calloc((size_t)n + 1, sizeof *v);
    ck_assert_ptr_nonnull(v);
    return v;
}

void test_fill_vector(double *b, int n, unsigned long long seed)
{
    int i;
    for (i = 1; i <= n; i++) b[i] = test_uniform(&seed);
}

void test_copy_matrix(double **dst, double *const *src, int n)
{
    int i;
    for (i = 0; i <= n; i++) memcpy(dst[i], src[i], ((size_t)n + 1) * sizeof(double));
}

double test_relative_residual(double *const *a, int n, const double *x, const double *b)
{
    double rmax = 0.0, amax = 0.0, xmax = 0.0;
    int i, j;
    for (i = 1; i <= n; i++) {
        double r = -b[i], row = 0.0;
        for (j = 1; j <= n; j++) {
            r += a[i][j] * x[j];
            row += fabs(a[i][j]);
        }
        rmax = fmax(rmax, fabs(r));
        amax = fmax(amax, row);
        xmax = fmax(xmax, fabs(x[i]));
    }
    return rmax / (amax * xmax);
}

double **test_new_separate_rows(int n)
{
    double **s = calloc((size_t)n + 1, sizeof *s);
    int i;
    ck_assert_ptr_nonnull(s);
    for (i = n; i >= 0; i--) {
        s[i] = malloc(((size_t)n + 1) * sizeof(double));
        ck_assert_ptr_nonnull(s[i]);
    }
    return s;
}

void test_free_rows(double **s, int n)
{
    int i;
    for (i = 0; i <= n; i++) free(s[i]);
    free(s);
}
