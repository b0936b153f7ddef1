/* The elastic table of fbf-bench (issue 21): the elastic model (FBF_MODEL_ELASTIC, src/elastic.c)
 * on the hung icosphere (radius 1, cap z >= 0.8 fixed, E = 1, rho g = 0.01): seconds to create the
 * body (the boundary-element matrices and K = M G^-1 H), the first step (the system's factor and
 * its solve) and a linear increment (a back-substitution), each against the limit of a dense
 * method of the same order measured in the same run: the library's LU (fbf_lu_decompose) and
 * OpenBLAS's dgetrf on a matrix of order 3N + 1, and one back-substitution of that LU. */
#include "bench.h"

#include "fiberfluid/paper.h"

#include <lapacke.h>

#include <stdlib.h>
#include <string.h>

/* A dense, diagonally dominant matrix of order n in the paper's layout; its LU seconds (ours and
 * OpenBLAS's) and one back-substitution's. */
static void dense_limits(int n, double *lu, double *blas, double *solve)
{
    double **a = fbf_matrix_alloc(n, NULL), *b = calloc((size_t)n + 1, sizeof *b), t0;
    int *indx = calloc((size_t)n + 1, sizeof *indx), i, j;
    lapack_int *piv = calloc((size_t)n, sizeof *piv);
    const int lda = (int)(a ? a[2] - a[1] : 0);
    *lu = *blas = *solve = -1.0;
    if (!a || !b || !indx || !piv) goto done;
    for (i = 1; i <= n; i++) {
        for (j = 1; j <= n; j++) a[i][j] = (double)((i * 7919 + j * 104729) % 1000) / 1000.0;
        a[i][i] += n;
        b[i] = 1.0;
    }
    t0 = now();
    if (fbf_lu_decompose(a, n, indx, NULL) == FBF_OK) *lu = now() - t0;
    t0 = now();
    if (fbf_lu_backsubstitute(a, n, indx, b) == FBF_OK) *solve = now() - t0;
    for (i = 1; i <= n; i++) {
        for (j = 1; j <= n; j++) a[i][j] = (double)((i * 7919 + j * 104729) % 1000) / 1000.0;
        a[i][i] += n;
    }
    t0 = now();
    if (LAPACKE_dgetrf(LAPACK_ROW_MAJOR, n, n, a[1] + 1, lda, piv) == 0) *blas = now() - t0;
done:
    fbf_matrix_free(a, NULL);
    free(b);
    free(indx);
    free(piv);
}

static void elastic_row(elastic_row_t *row, int subdivisions)
{
    fbf_mesh m;
    fbf_body_def def;
    fbf_body *b = NULL;
    const double g[3] = {0.0, 0.0, -1.0};
    double t0;
    int i;
    memset(row, 0, sizeof *row);
    row->create = row->first = row->increment = -1.0;
    if (fbf_mesh_icosphere(subdivisions, 1.0, NULL, &m) != FBF_OK) return;
    row->N = m.vertex_count;
    def = fbf_default_body_def();
    def.vertex_count = m.vertex_count;
    def.positions = m.positions;
    def.triangle_count = m.triangle_count;
    def.triangles = m.triangles;
    def.model = FBF_MODEL_ELASTIC;
    def.density = 0.01;
    t0 = now();
    if (fbf_body_create(&def, &b) == FBF_OK) {
        row->create = now() - t0;
        for (i = 0; i < m.vertex_count; i++)
            if (m.positions[3 * i + 2] >= 0.8) fbf_body_fix(b, i, FBF_AXIS_ALL);
        fbf_body_set_acceleration(b, g);
        t0 = now();
        if (fbf_body_step(b, 1) == FBF_OK) row->first = now() - t0;
        fbf_body_set_density(b, 0.02);
        t0 = now();
        if (fbf_body_step(b, 1) == FBF_OK) row->increment = now() - t0;
    }
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    dense_limits(3 * row->N + 1, &row->lu, &row->blas, &row->solve);
}

int bench_elastic(elastic_table *t, const bench_options *o)
{
    static const int levels[] = {3, 4};
    int k, failed = 0;
    t->count = 0;
    for (k = 0; k < (o->quick ? 1 : 2); k++) {
        elastic_row(&t->rows[t->count++], levels[k]);
        failed |= t->rows[k].create < 0.0 || t->rows[k].first < 0.0 || t->rows[k].increment < 0.0;
    }
    return failed;
}

void elastic_table_print(const elastic_table *t, FILE *out)
{
    int k;
    fprintf(out, "\nelastic model (boundary elements, hung sphere): seconds, and over the dense LU "
                 "of order 3N+1 (ours; OpenBLAS dgetrf beside it)\n");
    fprintf(out, "%6s %10s %10s %10s %9s %9s %11s %10s %10s\n", "N", "create", "first step",
            "increment", "LU", "dgetrf", "(c+f)/LU", "inc/solve", "c+f/dgetrf");
    for (k = 0; k < t->count; k++) {
        const elastic_row_t *r = &t->rows[k];
        fprintf(out, "%6d %10.3f %10.3f %10.5f %9.3f %9.3f %10.1fx %9.1fx %9.1fx\n", r->N,
                r->create, r->first, r->increment, r->lu, r->blas, (r->create + r->first) / r->lu,
                r->increment / r->solve, (r->create + r->first) / r->blas);
    }
}

void elastic_table_json(const elastic_table *t, FILE *f)
{
    int k;
    fprintf(f, "  \"elastic\": [");
    for (k = 0; k < t->count; k++) {
        const elastic_row_t *r = &t->rows[k];
        fprintf(f, "%s\n    {\"N\": %d, \"create_s\": %.6g, \"first_step_s\": %.6g, "
                   "\"increment_s\": %.6g, \"lu_s\": %.6g, \"dgetrf_s\": %.6g, \"solve_s\": %.6g}",
                k ? "," : "", r->N, r->create, r->first, r->increment, r->lu, r->blas, r->solve);
    }
    fprintf(f, "]");
}
