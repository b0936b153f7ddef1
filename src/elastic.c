/* The elastic model's stiffness by collocation boundary elements (src/elastic.h says what and
 * why; docs/method.md, "The elastic model"). */
#include "elastic.h"

#include "common.h"
#include "dense_kernels.h"
#include "fiberfluid/paper.h"
#include "timer.h"

#include <math.h>
#include <string.h>

#define FBF__PI 3.14159265358979323846

/* ---------------------------------------------------------------------------------------------
 * Kelvin's solution (../shared/design/elastic.md).
 */

void fbf__kelvin(const double r[3], const double n[3], double mu, double nu, double U[3][3],
                 double T[3][3])
{
    const double len = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    const double e[3] = {r[0] / len, r[1] / len, r[2] / len};
    const double drdn = e[0] * n[0] + e[1] * n[1] + e[2] * n[2];
    const double cu = 1.0 / (16.0 * FBF__PI * mu * (1.0 - nu) * len);
    const double ct = -1.0 / (8.0 * FBF__PI * (1.0 - nu) * len * len);
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            const double kron = i == j ? 1.0 : 0.0;
            U[i][j] = cu * ((3.0 - 4.0 * nu) * kron + e[i] * e[j]);
            T[i][j] = ct * (drdn * ((1.0 - 2.0 * nu) * kron + 3.0 * e[i] * e[j]) -
                            (1.0 - 2.0 * nu) * (e[i] * n[j] - e[j] * n[i]));
        }
}

/* ---------------------------------------------------------------------------------------------
 * The surface and the two matrices, G in columns 1..n and H in n+1..2n of the rows W[1..n].
 */

typedef struct bem {
    int N, F, n;
    const double *x;    /* 3N positions */
    const int *tri;     /* 3F */
    double mu, nu;
    double *area;       /* F */
    double *normal;     /* 3F, unit */
    double *size;       /* F: longest edge */
    double **W;         /* rows 1..n of 2n + 1 doubles (column 0 unused) */
    double *block;      /* W's storage */
} bem;

/* The 7-point rule of degree 5 on a triangle (Strang and Fix; Dunavant): barycentric points and
 * weights summing to 1. */
static const double rule7[7][4] = {
    {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 0.225},
    {0.059715871789770, 0.470142064105115, 0.470142064105115, 0.132394152788506},
    {0.470142064105115, 0.059715871789770, 0.470142064105115, 0.132394152788506},
    {0.470142064105115, 0.470142064105115, 0.059715871789770, 0.132394152788506},
    {0.797426985353087, 0.101286507323456, 0.101286507323456, 0.125939180544827},
    {0.101286507323456, 0.797426985353087, 0.101286507323456, 0.125939180544827},
    {0.101286507323456, 0.101286507323456, 0.797426985353087, 0.125939180544827},
};

/* 8-point Gauss-Legendre on [0, 1]: points and weights. */
static const double gauss8[8][2] = {
    {0.019855071751231856, 0.050614268145188},
    {0.101666761293186630, 0.111190517226687},
    {0.237233795041835510, 0.156853322938944},
    {0.408282678752175120, 0.181341891689181},
    {0.591717321247824880, 0.181341891689181},
    {0.762766204958164490, 0.156853322938944},
    {0.898333238706813370, 0.111190517226687},
    {0.980144928248768130, 0.050614268145188},
};

static void vertex(const bem *m, int v, double p[3])
{
    p[0] = m->x[3 * v];
    p[1] = m->x[3 * v + 1];
    p[2] = m->x[3 * v + 2];
}

static void triangle_geometry(bem *m, int e)
{
    double a[3], b[3], c[3], u[3], v[3], w[3], cr[3], len;
    int k;
    vertex(m, m->tri[3 * e], a);
    vertex(m, m->tri[3 * e + 1], b);
    vertex(m, m->tri[3 * e + 2], c);
    for (k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = c[k] - b[k];
    }
    cr[0] = u[1] * v[2] - u[2] * v[1];
    cr[1] = u[2] * v[0] - u[0] * v[2];
    cr[2] = u[0] * v[1] - u[1] * v[0];
    len = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
    m->area[e] = 0.5 * len;
    for (k = 0; k < 3; k++) m->normal[3 * e + k] = cr[k] / len;
    m->size[e] = sqrt(fmax(fmax(u[0] * u[0] + u[1] * u[1] + u[2] * u[2],
                                v[0] * v[0] + v[1] * v[1] + v[2] * v[2]),
                           w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
}

/* One integration point y of triangle e (shape values phi[3] at it, weight w including the
 * area) for the collocation vertex i at x: G_ij += U phi_a w, H_ij += T phi_a w for the
 * triangle's vertices a (skipping the local vertex `skip_h` in H: -1 for none). */
static void add_point(bem *m, int i, const double x[3], int e, const double y[3],
                      const double phi[3], double w, int skip_h)
{
    const int N = m->N, n = m->n;
    const double r[3] = {y[0] - x[0], y[1] - x[1], y[2] - x[2]};
    double U[3][3], T[3][3];
    int a, d, k;
    fbf__kelvin(r, m->normal + 3 * e, m->mu, m->nu, U, T);
    for (a = 0; a < 3; a++) {
        const int j = m->tri[3 * e + a];
        const double c = phi[a] * w;
        for (d = 0; d < 3; d++) {
            double *row = m->W[1 + i + d * N];
            for (k = 0; k < 3; k++) {
                row[1 + j + k * N] += U[d][k] * c;
                if (a != skip_h) row[n + 1 + j + k * N] += T[d][k] * c;
            }
        }
    }
}

/* The regular integral over the part of triangle e with barycentric corners L[3][3], at
 * subdivision depth `depth`: the 7-point rule once the part is far from x, else its four
 * halves. */
static void integrate_part(bem *m, int i, const double x[3], int e, double L[3][3], int depth)
{
    double P[3][3], c[3] = {0, 0, 0}, dist2;
    const double part = m->size[e] / (double)(1 << depth), area = m->area[e] / (double)(1 << 2 * depth);
    int a, k, q;
    for (a = 0; a < 3; a++) vertex(m, m->tri[3 * e + a], P[a]);
    for (k = 0; k < 3; k++) {
        for (a = 0; a < 3; a++) c[k] += (L[0][a] + L[1][a] + L[2][a]) / 3.0 * P[a][k];
    }
    dist2 = (c[0] - x[0]) * (c[0] - x[0]) + (c[1] - x[1]) * (c[1] - x[1]) +
            (c[2] - x[2]) * (c[2] - x[2]);
    if (dist2 >= 6.25 * part * part || depth == 6) {
        for (q = 0; q < 7; q++) {
            double phi[3], y[3] = {0, 0, 0};
            for (a = 0; a < 3; a++)
                phi[a] = rule7[q][0] * L[0][a] + rule7[q][1] * L[1][a] + rule7[q][2] * L[2][a];
            for (k = 0; k < 3; k++)
                for (a = 0; a < 3; a++) y[k] += phi[a] * P[a][k];
            add_point(m, i, x, e, y, phi, rule7[q][3] * area, -1);
        }
        return;
    }
    { /* the four halves: corners and edge midpoints */
        double M[3][3], S[3][3];
        int s;
        for (a = 0; a < 3; a++)
            for (k = 0; k < 3; k++) M[a][k] = 0.5 * (L[a][k] + L[(a + 1) % 3][k]);
        for (s = 0; s < 3; s++) { /* the corner triangles: L[s], M[s], M[s-1] */
            for (k = 0; k < 3; k++) {
                S[0][k] = L[s][k];
                S[1][k] = M[s][k];
                S[2][k] = M[(s + 2) % 3][k];
            }
            integrate_part(m, i, x, e, S, depth + 1);
        }
        integrate_part(m, i, x, e, M, depth + 1);
    }
}

/* Triangle e with the collocation vertex at its local corner `at`: Duffy's collapsed square
 * about it, y = x + s ((1 - t)(P1 - x) + t (P2 - x)), dy = 2 A s ds dt, so U's 1/r times s is
 * smooth. H skips the collocation vertex's own shape function (the rigid-body identity gives
 * it); at nu = 0.5, T vanishes on the flat triangle (dr/dn = 0) and is not added at all. */
static void integrate_singular(bem *m, int i, const double x[3], int e, int at)
{
    double P[3][3];
    int a, k, g, h;
    for (a = 0; a < 3; a++) vertex(m, m->tri[3 * e + (at + a) % 3], P[a]);
    for (g = 0; g < 8; g++)
        for (h = 0; h < 8; h++) {
            const double s = gauss8[g][0], t = gauss8[h][0];
            double local[3], phi[3], y[3];
            local[0] = 1.0 - s;
            local[1] = s * (1.0 - t);
            local[2] = s * t;
            for (k = 0; k < 3; k++) {
                y[k] = local[0] * P[0][k] + local[1] * P[1][k] + local[2] * P[2][k];
                phi[(at + k) % 3] = local[k];
            }
            if (m->nu >= 0.5) { /* G only */
                const double nu = m->nu;
                double U[3][3], T[3][3], r[3];
                const double w = gauss8[g][1] * gauss8[h][1] * 2.0 * m->area[e] * s;
                int b, d, c;
                for (k = 0; k < 3; k++) r[k] = y[k] - x[k];
                fbf__kelvin(r, m->normal + 3 * e, m->mu, nu, U, T);
                for (b = 0; b < 3; b++) {
                    const int j = m->tri[3 * e + b];
                    for (d = 0; d < 3; d++)
                        for (c = 0; c < 3; c++)
                            m->W[1 + i + d * m->N][1 + j + c * m->N] += U[d][c] * phi[b] * w;
                }
            } else {
                add_point(m, i, x, e, y, phi,
                          gauss8[g][1] * gauss8[h][1] * 2.0 * m->area[e] * s, at);
            }
        }
}

static void assemble(bem *m)
{
    int i, e;
    for (i = 0; i < m->N; i++) {
        double x[3];
        vertex(m, i, x);
        for (e = 0; e < m->F; e++) {
            const int *t = m->tri + 3 * e;
            const int at = t[0] == i ? 0 : t[1] == i ? 1 : t[2] == i ? 2 : -1;
            double L[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
            if (at >= 0)
                integrate_singular(m, i, x, e, at);
            else
                integrate_part(m, i, x, e, L, 0);
        }
    }
}

/* The rigid-translation identity: a translation gives no traction, so each vertex's diagonal
 * block of H (its free term and strongly singular part) is minus the sum of its row's others. */
static void free_terms(bem *m)
{
    const int N = m->N, n = m->n;
    int i, j, d, k;
    for (i = 0; i < N; i++)
        for (d = 0; d < 3; d++) {
            double *row = m->W[1 + i + d * N] + n + 1;
            for (k = 0; k < 3; k++) {
                double sum = 0.0;
                for (j = 0; j < N; j++)
                    if (j != i) sum += row[j + k * N];
                row[i + k * N] = -sum;
            }
        }
}

/* ---------------------------------------------------------------------------------------------
 * The consistent mass matrix M (per axis, the same for each) applied to rows: out = M in.
 */

/* Vertex unit normals (area weighted) into nrm (3N, xyz per vertex); the total area. */
static double vertex_normals(const bem *m, double *nrm)
{
    double total = 0.0;
    int e, a, k, v;
    memset(nrm, 0, 3 * (size_t)m->N * sizeof *nrm);
    for (e = 0; e < m->F; e++) {
        total += m->area[e];
        for (a = 0; a < 3; a++)
            for (k = 0; k < 3; k++) nrm[3 * m->tri[3 * e + a] + k] += m->area[e] * m->normal[3 * e + k];
    }
    for (v = 0; v < m->N; v++) {
        const double l = sqrt(nrm[3 * v] * nrm[3 * v] + nrm[3 * v + 1] * nrm[3 * v + 1] +
                              nrm[3 * v + 2] * nrm[3 * v + 2]);
        for (k = 0; k < 3; k++) nrm[3 * v + k] = l > 0.0 ? nrm[3 * v + k] / l : 0.0;
    }
    return total;
}

/* At nu = 0.5 a uniform pressure moves nothing, so G n = 0 in the continuum: G becomes
 * G + beta nu (M nu)^T / |Gamma| (src/elastic.h), beta = sqrt(|Gamma| / 4 pi) / mu, the size of
 * G's own entries' scale. */
static fbf_status complete_G(bem *m, const fbf_allocator *al)
{
    const int N = m->N;
    double *nrm = fbf__calloc(al, 6 * (size_t)N, sizeof *nrm), *mn, total, beta;
    int e, a, b, k, i, j, d;
    if (!nrm) return FBF_E_NOMEM;
    mn = nrm + 3 * N;
    total = vertex_normals(m, nrm);
    for (e = 0; e < m->F; e++) /* mn = M nu */
        for (a = 0; a < 3; a++)
            for (b = 0; b < 3; b++) {
                const double c = m->area[e] * (a == b ? 1.0 / 6.0 : 1.0 / 12.0);
                const int p = m->tri[3 * e + a], q = m->tri[3 * e + b];
                for (k = 0; k < 3; k++) mn[3 * p + k] += c * nrm[3 * q + k];
            }
    beta = sqrt(total / (4.0 * FBF__PI)) / m->mu;
    for (i = 0; i < N; i++)
        for (d = 0; d < 3; d++) {
            double *row = m->W[1 + i + d * N];
            const double c = beta * nrm[3 * i + d] / total;
            for (j = 0; j < N; j++)
                for (k = 0; k < 3; k++) row[1 + j + k * N] += c * mn[3 * j + k];
        }
    fbf__free(al, nrm);
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * H's columns through G's factor: W[.][n+1..2n] becomes G^-1 H, by blocks so the updates run on
 * the dense kernels (the LU's own).
 */

enum { BLOCK = 256 };

static int min_int(int a, int b) { return a < b ? a : b; }

static void forward(const fbf__dense_kernels *k, double **W, int n)
{
    const int c0 = n + 1, c1 = 2 * n + 1;
    int B0, b0;
    for (B0 = 1; B0 <= n; B0 += BLOCK) {
        const int B1 = min_int(B0 + BLOCK, n + 1);
        for (b0 = B0; b0 < B1; b0 += FBF__DENSE_PANEL) {
            const int b1 = min_int(b0 + FBF__DENSE_PANEL, B1);
            fbf__dense_trsm_small(k, W, b0, b1, c0, c1);
            if (b1 < B1) fbf__dense_update(k, W, b1, B1, c0, c1, b0, b1);
        }
        if (B1 <= n) fbf__dense_update(k, W, B1, n + 1, c0, c1, B0, B1);
    }
}

/* Rows [p0, p1) (a panel) become U11^-1 times themselves, U11 the upper triangle there. */
static void upper_panel(double **W, int n, int p0, int p1)
{
    const int c0 = n + 1, c1 = 2 * n + 1;
    int r, c, j;
    for (r = p1 - 1; r >= p0; r--) {
        double *x = W[r];
        const double inv = 1.0 / W[r][r];
        for (c = r + 1; c < p1; c++) {
            const double u = W[r][c];
            const double *y = W[c];
            for (j = c0; j < c1; j++) x[j] -= u * y[j];
        }
        for (j = c0; j < c1; j++) x[j] *= inv;
    }
}

static void backward(const fbf__dense_kernels *k, double **W, int n)
{
    const int c0 = n + 1, c1 = 2 * n + 1;
    int B1 = n + 1;
    while (B1 > 1) {
        const int B0 = B1 - BLOCK > 1 ? B1 - BLOCK : 1;
        int p1 = B1;
        while (p1 > B0) {
            const int p0 = p1 - FBF__DENSE_PANEL > B0 ? p1 - FBF__DENSE_PANEL : B0;
            upper_panel(W, n, p0, p1);
            if (p0 > B0) fbf__dense_update(k, W, B0, p0, c0, c1, p0, p1);
            p1 = p0;
        }
        if (B0 > 1) fbf__dense_update(k, W, 1, B0, c0, c1, B0, B1);
        B1 = B0;
    }
}

static fbf_status solve_H(bem *m, const fbf_allocator *al)
{
    const int n = m->n;
    const fbf__dense_kernels *k = fbf__dense_kernels_pick(0);
    int *indx = fbf__calloc(al, (size_t)n + 1, sizeof *indx);
    fbf_status st;
    int i, j;
    if (!indx) return FBF_E_NOMEM;
    st = fbf_lu_decompose(m->W, n, indx, NULL);
    if (st == FBF_OK) {
        for (i = 1; i <= n; i++) /* P H: the swaps in the order they were made */
            if (indx[i] != i) {
                double *a = m->W[i], *b = m->W[indx[i]];
                for (j = n + 1; j <= 2 * n; j++) {
                    const double t = a[j];
                    a[j] = b[j];
                    b[j] = t;
                }
            }
        forward(k, m->W, n);
        backward(k, m->W, n);
    }
    fbf__free(al, indx);
    return st;
}

/* ---------------------------------------------------------------------------------------------
 * K = M G^-1 H, symmetric, rigid motions projected out.
 */

static void mass_times(const bem *m, double *K)
{
    const int N = m->N, n = m->n;
    int e, a, b, d, c;
    memset(K, 0, (size_t)n * (size_t)n * sizeof *K);
    for (e = 0; e < m->F; e++)
        for (a = 0; a < 3; a++)
            for (b = 0; b < 3; b++) {
                const double w = m->area[e] * (a == b ? 1.0 / 6.0 : 1.0 / 12.0);
                const int p = m->tri[3 * e + a], q = m->tri[3 * e + b];
                for (d = 0; d < 3; d++) {
                    double *out = K + (size_t)(p + d * N) * (size_t)n;
                    const double *in = m->W[1 + q + d * N] + n + 1;
                    for (c = 0; c < n; c++) out[c] += w * in[c];
                }
            }
}

static double symmetrise(double *K, int n)
{
    double skew = 0.0, sym = 0.0;
    int i, j;
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++) {
            double *a = K + (size_t)i * n + j, *b = K + (size_t)j * n + i;
            const double s = 0.5 * (*a + *b), t = 0.5 * (*a - *b);
            skew += 2.0 * t * t;
            sym += 2.0 * s * s;
            *a = *b = s;
        }
    for (i = 0; i < n; i++) sym += K[(size_t)i * n + i] * K[(size_t)i * n + i];
    return sym > 0.0 ? sqrt(skew / sym) : 0.0;
}

/* Q[6][n]: an orthonormal basis of the rigid motions (three translations, three rotations
 * about the centroid), by Gram-Schmidt. */
static void rigid_basis(const bem *m, double *Q)
{
    const int N = m->N, n = m->n;
    double c[3] = {0, 0, 0};
    int i, k, q, p;
    for (i = 0; i < N; i++)
        for (k = 0; k < 3; k++) c[k] += m->x[3 * i + k] / N;
    memset(Q, 0, 6 * (size_t)n * sizeof *Q);
    for (i = 0; i < N; i++) {
        const double r[3] = {m->x[3 * i] - c[0], m->x[3 * i + 1] - c[1], m->x[3 * i + 2] - c[2]};
        for (k = 0; k < 3; k++) {
            Q[k * n + i + k * N] = 1.0;
            /* omega_k x r: component (k+1) gets -r[k+2], component (k+2) gets r[k+1] */
            Q[(3 + k) * n + i + ((k + 1) % 3) * N] = -r[(k + 2) % 3];
            Q[(3 + k) * n + i + ((k + 2) % 3) * N] = r[(k + 1) % 3];
        }
    }
    for (q = 0; q < 6; q++) {
        double *v = Q + (size_t)q * n, len = 0.0;
        for (p = 0; p < q; p++) {
            const double *u = Q + (size_t)p * n;
            double dot = 0.0;
            for (i = 0; i < n; i++) dot += u[i] * v[i];
            for (i = 0; i < n; i++) v[i] -= dot * u[i];
        }
        for (i = 0; i < n; i++) len += v[i] * v[i];
        len = sqrt(len);
        for (i = 0; i < n; i++) v[i] /= len;
    }
}

/* K = P K P with P = I - Q Q^T (K symmetric): K - A Q^T - Q A^T + Q (Q^T A) Q^T with A = K Q.
 * Returns max_q |K q| / |K|_F before. */
static fbf_status project_rigid(const bem *m, double *K, const fbf_allocator *al, double *rigid)
{
    const int n = m->n;
    double *Q = fbf__calloc(al, 12 * (size_t)n + 36, sizeof *Q), *A, *C, norm = 0.0;
    int i, j, q, p;
    if (!Q) return FBF_E_NOMEM;
    A = Q + 6 * (size_t)n;
    C = A + 6 * (size_t)n;
    rigid_basis(m, Q);
    for (i = 0; i < n; i++) {
        const double *row = K + (size_t)i * n;
        for (j = 0; j < n; j++) norm += row[j] * row[j];
        for (q = 0; q < 6; q++) {
            double dot = 0.0;
            const double *v = Q + (size_t)q * n;
            for (j = 0; j < n; j++) dot += row[j] * v[j];
            A[(size_t)q * n + i] = dot;
        }
    }
    *rigid = 0.0;
    for (q = 0; q < 6; q++) {
        double len = 0.0;
        for (i = 0; i < n; i++) len += A[(size_t)q * n + i] * A[(size_t)q * n + i];
        *rigid = fmax(*rigid, norm > 0.0 ? sqrt(len / norm) : 0.0);
        for (p = 0; p < 6; p++) {
            double dot = 0.0;
            for (i = 0; i < n; i++) dot += Q[(size_t)q * n + i] * A[(size_t)p * n + i];
            C[6 * q + p] = dot;
        }
    }
    for (i = 0; i < n; i++) {
        double *row = K + (size_t)i * n;
        double qa[6]; /* (Q C)_i. */
        for (p = 0; p < 6; p++) {
            qa[p] = 0.0;
            for (q = 0; q < 6; q++) qa[p] += Q[(size_t)q * n + i] * C[6 * q + p];
        }
        for (q = 0; q < 6; q++) {
            const double a_iq = A[(size_t)q * n + i], q_iq = Q[(size_t)q * n + i];
            const double *Aq = A + (size_t)q * n, *Qq = Q + (size_t)q * n;
            for (j = 0; j < n; j++) row[j] += -a_iq * Qq[j] - q_iq * Aq[j] + qa[q] * Qq[j];
        }
    }
    fbf__free(al, Q);
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * Entry point.
 */

static void bem_free(bem *m, const fbf_allocator *al)
{
    fbf__free(al, m->area);
    fbf__free(al, m->W);
    fbf__free(al, m->block);
}

static fbf_status bem_alloc(bem *m, const fbf_allocator *al)
{
    const size_t n = (size_t)m->n, stride = (2 * n + 1 + 7) / 8 * 8;
    size_t i;
    m->area = fbf__calloc(al, 5 * (size_t)m->F, sizeof(double));
    m->W = fbf__calloc(al, n + 1, sizeof *m->W);
    m->block = n > ((size_t)-1) / sizeof(double) / stride ? NULL
                                                          : fbf__calloc(al, n * stride, sizeof(double));
    if (!m->area || !m->W || !m->block) return FBF_E_NOMEM;
    m->normal = m->area + m->F;
    m->size = m->normal + 3 * (size_t)m->F;
    for (i = 1; i <= n; i++) m->W[i] = m->block + (i - 1) * stride;
    return FBF_OK;
}

static int all_finite(const double *K, size_t count)
{
    size_t i;
    for (i = 0; i < count; i++)
        if (!fbf__is_finite(K[i])) return 0;
    return 1;
}

fbf_status fbf__elastic_stiffness(int N, const double *positions, int F, const int *triangles,
                                  double E, double nu, const fbf_allocator *a, double **out,
                                  fbf__elastic_report *report)
{
    const double t0 = fbf__seconds();
    bem m;
    double *K = NULL;
    fbf_status st;
    int e;
    memset(&m, 0, sizeof m);
    *out = NULL;
    m.N = N;
    m.F = F;
    m.n = 3 * N;
    m.x = positions;
    m.tri = triangles;
    m.nu = nu;
    m.mu = E / (2.0 * (1.0 + nu));
    if ((st = bem_alloc(&m, a)) != FBF_OK) goto done;
    for (e = 0; e < F; e++) triangle_geometry(&m, e);
    assemble(&m);
    free_terms(&m);
    if (nu >= 0.5 && (st = complete_G(&m, a)) != FBF_OK) goto done;
    if ((st = solve_H(&m, a)) != FBF_OK) goto done;
    if (!(K = fbf__calloc(a, (size_t)m.n * (size_t)m.n, sizeof *K))) {
        st = FBF_E_NOMEM;
        goto done;
    }
    mass_times(&m, K);
    report->asymmetry = symmetrise(K, m.n);
    if ((st = project_rigid(&m, K, a, &report->rigid)) != FBF_OK) goto done;
    (void)symmetrise(K, m.n); /* the projection's rounding: symmetric to the last bit */
    if (!all_finite(K, (size_t)m.n * (size_t)m.n)) st = FBF_E_NOT_FINITE;
done:
    bem_free(&m, a);
    if (st != FBF_OK) {
        fbf__free(a, K);
        K = NULL;
    }
    *out = K;
    report->seconds = fbf__seconds() - t0;
    return st;
}
