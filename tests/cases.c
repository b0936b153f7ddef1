#include "cases.h"

#include <check.h>
#include <math.h>
#include <string.h>

static void load_icosphere2(fbf_paper *p, sphere_run *out)
{
    fbf_mesh m;
    int i;
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.0, NULL, &m), FBF_OK);
    ck_assert_int_eq(fbf_paper_init_mesh(p, m.vertex_count, m.positions, m.triangle_count,
                                         m.triangles, NULL), FBF_OK);
    out->N = m.vertex_count;
    memcpy(out->rest, m.positions, sizeof out->rest);
    for (i = 0; i < out->N; i++) out->fixed[i] = m.positions[3 * i + 2] >= 0.8 - 1e-9;
    fbf_mesh_free(&m);
}

static void geometry(fbf_paper *p)
{
    ck_assert_int_eq(fbf_vector_A(p), FBF_OK);
    ck_assert_int_eq(fbf_neighborhoods(p), FBF_OK);
    ck_assert_int_eq(fbf_vector_S(p), FBF_OK);
}

void run_paper_sphere(int gravity_steps, sphere_run *out)
{
    run_paper_sphere_mode(gravity_steps, 0, out);
}

void run_paper_sphere_mode(int gravity_steps, int nonlinear, sphere_run *out)
{
    fbf_paper p;
    double S[3][163];
    int i, d, step, N;
    memset(out, 0, sizeof *out);
    load_icosphere2(&p, out);
    N = p.NVertex;
    ck_assert_int_eq(N, 162);
    p.Yx = p.Yy = p.Yz = 3.0;
    p.gamma = 3.0;
    for (i = 1; i <= N; i++)
        for (d = 0; d < 3; d++) p.Fixed[i + d * N] = out->fixed[i - 1];
    geometry(&p);
    ck_assert_int_eq(fbf_matrix_A(&p), FBF_OK);
    for (i = 1; i <= N; i++) { /* the matrix's S, for the volume row check */
        S[0][i] = p.PerpendicularVertexX[i];
        S[1][i] = p.PerpendicularVertexY[i];
        S[2][i] = p.PerpendicularVertexZ[i];
    }
    ck_assert_int_eq(fbf_lu_decompose(p.A, p.n, p.indx, NULL), FBF_OK);
    p.gd = 1.0; /* each step adds rho * 1 m/s^2 */
    for (step = 1; step <= gravity_steps; step++) {
        double dot = 0.0, scale = 0.0;
        if (step > 1) geometry(&p); /* S_i, h_i of the current shape (docs/method.md) */
        if (step > 1 && nonlinear) { /* the paper's loop: A of the current shape, factored */
            ck_assert_int_eq(fbf_matrix_A(&p), FBF_OK);
            for (i = 1; i <= N; i++) {
                S[0][i] = p.PerpendicularVertexX[i];
                S[1][i] = p.PerpendicularVertexY[i];
                S[2][i] = p.PerpendicularVertexZ[i];
            }
            ck_assert_int_eq(fbf_lu_decompose(p.A, p.n, p.indx, NULL), FBF_OK);
        }
        ck_assert_int_eq(fbf_vector_B(&p), FBF_OK);
        ck_assert_int_eq(fbf_lu_backsubstitute(p.A, p.n, p.indx, p.B), FBF_OK);
        for (i = 1; i <= N; i++) {
            const double du[3] = {p.B[i], p.B[i + N], p.B[i + 2 * N]};
            for (d = 0; d < 3; d++) {
                dot += S[d][i] * du[d];
                scale += fabs(S[d][i] * du[d]);
            }
            p.X[i] += du[0];
            p.Y[i] += du[1];
            p.Z[i] += du[2];
        }
        out->pressure += p.B[p.n];
        if (fabs(dot) / scale > out->worst_volume_row) out->worst_volume_row = fabs(dot) / scale;
    }
    for (i = 1; i <= N; i++) {
        out->positions[3 * (i - 1)] = p.X[i];
        out->positions[3 * (i - 1) + 1] = p.Y[i];
        out->positions[3 * (i - 1) + 2] = p.Z[i];
    }
    fbf_paper_free(&p);
}

/* The paper's rectangle: corners 1 (-15,-20), 2 (15,-20), 3 (15,20), 4 (-15,20), CCW edges. */
void paper_rectangle(fbf_paper *p)
{
    static const double x[] = {0, -15, 15, 15, -15}, y[] = {0, -20, -20, 20, 20};
    int i;
    ck_assert_int_eq(fbf_paper_init(p, 2, 4, 4, NULL), FBF_OK);
    for (i = 1; i <= 4; i++) {
        p->X[i] = x[i];
        p->Y[i] = y[i];
        p->V[1][i] = i;
        p->V[2][i] = i % 4 + 1;
    }
    p->Yx = p->Yy = 360.0;
    p->Fixed[1] = p->Fixed[1 + 4] = 1; /* lower left: x and y */
    p->Fixed[2 + 4] = 1;               /* lower right: y */
    p->ForceY[3] = p->ForceY[4] = 1680.0;
}
