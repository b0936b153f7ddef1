/* The paper's system: matrix_A (Eq. 3-7 and the boundary conditions) and vector_B (Eq. 4). */
#include "assembly.h"

#include "fiberfluid/paper.h"
#include "cull.h"
#include "common.h"

#include <math.h>

static double distance(const fbf_paper *p, int i, int j)
{
    double dx = p->X[i] - p->X[j], dy = p->Y[i] - p->Y[j];
    double dz = p->Dim == 3 ? p->Z[i] - p->Z[j] : 0.0;
    return sqrt(dx * dx + dy * dy + dz * dz);
}

static double rest_distance(const fbf_paper *p, int i, int j)
{
    double dx = p->X0[i] - p->X0[j], dy = p->Y0[i] - p->Y0[j];
    double dz = p->Dim == 3 ? p->Z0[i] - p->Z0[j] : 0.0;
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* Young's modulus of fiber ij in direction d: Y_d, or the strain law of Y_d. */
static fbf_status fiber_young(const fbf_paper *p, int i, int j, int d, double length, double *Y)
{
    const double Yd[3] = {p->Yx, p->Yy, p->Yz};
    *Y = Yd[d];
    if (!p->YoungLaw) return FBF_OK;
    *Y = p->YoungLaw(Yd[d], length / rest_distance(p, i, j) - 1.0, p->YoungUser);
    if (!fbf__is_finite(*Y)) return FBF_E_NOT_FINITE;
    return *Y > 0.0 ? FBF_OK : FBF_E_INVALID_ARGUMENT;
}

int fbf_fiber_kept(const fbf_paper *p, int i, int j)
{
    if (p->Kept && !fbf__cull_is_kept(p->Kept, p->NVertex, i - 1, j - 1)) return 0;
    if (!(p->FiberCutoff > 0.0)) return 1;
    return (p->X0 ? rest_distance(p, i, j) : distance(p, i, j)) <= p->FiberCutoff;
}

/* What left vertex i without a bulk fiber: the cutoff, the culling or both. */
static void no_fiber_message(const fbf_paper *p, int i, char *err, size_t size)
{
    char cutoff[48] = "";
    if (p->FiberCutoff > 0.0)
        fbf__message(cutoff, sizeof cutoff, "fiber_cutoff %g", p->FiberCutoff);
    fbf__message(err, size, "vertex %d keeps no bulk fiber (%s%s%s): raise fiber_cutoff or leave "
                 "the culling off", i - 1, cutoff, cutoff[0] && p->Kept ? " and " : "",
                 p->Kept ? "concave culling" : "");
}

fbf_status fbf__count_connections(fbf_paper *p, char *err, size_t size)
{
    int i, j;
    if (!p || !p->X) return FBF_E_INVALID_ARGUMENT;
    if (!p->Connections &&
        !(p->Connections = fbf__calloc(&p->allocator, (size_t)p->NVertex + 1, sizeof(int)))) {
        fbf__message(err, size, "out of memory for the connection counts");
        return FBF_E_NOMEM;
    }
    for (i = 1; i <= p->NVertex; i++) {
        p->Connections[i] = 0;
        for (j = 1; j <= p->NVertex; j++) p->Connections[i] += j != i && fbf_fiber_kept(p, i, j);
        if (p->Connections[i] == 0) {
            no_fiber_message(p, i, err, size);
            return FBF_E_BAD_MESH;
        }
    }
    return FBF_OK;
}

fbf_status fbf_count_connections(fbf_paper *p) { return fbf__count_connections(p, NULL, 0); }

/* The bulk weights w_ij = c (S_i + S_j) / |s_i - s_j| of Eq. 6 for j in [j0, j1) about the
 * point x = (xi, yi, zi) with S_i = si: row[j] = -w_ij, and with scatter sum[j] += w_ij (the
 * other end's diagonal, when each pair is computed once); returns their sum (+inf when a vertex
 * sits on x). Blocks of 8 the compiler vectorises; on x86 with GCC or Clang compiled a second
 * time for AVX-512 (8 square roots and divisions at once), picked at run time. */
typedef struct weight_args {
    const double *X, *Y, *Z, *S;
    double xi, yi, zi, si, c;
} weight_args;

#define FIBER_WEIGHTS(name, target, scatter)                                                     \
    target static double name(const weight_args *a, int j0, int j1, double *restrict row,       \
                              double *restrict sum)                                              \
    {                                                                                            \
        const double *X = a->X, *Yc = a->Y, *Z = a->Z, *S = a->S;                                \
        const double xi = a->xi, yi = a->yi, zi = a->zi, si = a->si, c = a->c;                   \
        double part[8] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};                               \
        int j = j0, t;                                                                           \
        for (; j + 8 <= j1; j += 8)                                                              \
            for (t = 0; t < 8; t++) {                                                            \
                const double dx = X[j + t] - xi, dy = Yc[j + t] - yi, dz = Z[j + t] - zi;        \
                const double w = c * (si + S[j + t]) / sqrt(dx * dx + dy * dy + dz * dz);        \
                row[j + t] = -w;                                                                 \
                if (scatter) sum[j + t] += w;                                                    \
                part[t] += w;                                                                    \
            }                                                                                    \
        for (; j < j1; j++) {                                                                    \
            const double dx = X[j] - xi, dy = Yc[j] - yi, dz = Z[j] - zi;                        \
            const double w = c * (si + S[j]) / sqrt(dx * dx + dy * dy + dz * dz);                \
            row[j] = -w;                                                                         \
            if (scatter) sum[j] += w;                                                            \
            part[0] += w;                                                                        \
        }                                                                                        \
        return fbf__sum8(part);                                                                  \
    }

typedef double (*weights_fn)(const weight_args *a, int j0, int j1, double *restrict row,
                             double *restrict sum);
typedef struct weight_kernels {
    weights_fn row, scatter;
} weight_kernels;

FIBER_WEIGHTS(weights_base, , 0)
FIBER_WEIGHTS(weights_scatter_base, , 1)
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__)) && \
    !defined(FBF_LU_NO_DISPATCH)
FIBER_WEIGHTS(weights_avx512, __attribute__((target("avx512f,fma"))), 0)
FIBER_WEIGHTS(weights_scatter_avx512, __attribute__((target("avx512f,fma"))), 1)
static weight_kernels pick_weights(void)
{
    const weight_kernels base = {weights_base, weights_scatter_base},
                         avx512 = {weights_avx512, weights_scatter_avx512};
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("fma") ? avx512 : base;
}
#else
static weight_kernels pick_weights(void)
{
    const weight_kernels base = {weights_base, weights_scatter_base};
    return base;
}
#endif

static weight_args weights_about(const fbf_paper *p, int i, double Y)
{
    weight_args a;
    a.X = p->X, a.Y = p->Y, a.Z = p->Z, a.S = p->PerpendicularVertex;
    a.xi = p->X[i], a.yi = p->Y[i], a.zi = p->Z[i], a.si = p->PerpendicularVertex[i];
    a.c = Y / (2.0 * (p->NVertex - 1));
    return a;
}

/* Eq. 6: w^d_ij = Y_d (|S_i| + |S_j|) / (2 (N-1) |s_i - s_j|) for every pair i != j. The fiber's
 * area is the mean of the two magnitudes (docs/method.md, Eq. 6: that reading gives the paper's
 * rectangle).
 * With Connections, 2 (N-1) becomes c_i + c_j (twice the fiber's mean connection count). */
/* bulk_fibers for the paper's plain case (every fiber, constant Y_d): one loop the compiler can
 * vectorise, since row assembly is the O(N^2) part of a factorization. */
static fbf_status bulk_fibers_plain(const fbf_paper *p, int i, double Y, double *row)
{
    const double *X = p->X, *Yc = p->Y, *Z = p->Z, *S = p->PerpendicularVertex;
    if (p->Dim == 3) { /* the kernel, on both sides of i */
        const weight_kernels k = pick_weights();
        const weight_args a = weights_about(p, i, Y);
        const double sum = k.row(&a, 1, i, row, NULL) + k.row(&a, i + 1, p->NVertex + 1, row, NULL);
        if (!fbf__is_finite(sum)) return FBF_E_BAD_MESH; /* two vertices at one place */
        row[i] = sum;
        return FBF_OK;
    }
    const double c = Y / (2.0 * (p->NVertex - 1)), xi = X[i], yi = Yc[i], zi = Z[i], si = S[i];
    double sum = 0.0, shortest = HUGE_VAL;
    int j;
    for (j = 1; j <= p->NVertex; j++) {
        const double dx = X[j] - xi, dy = Yc[j] - yi, dz = p->Dim == 3 ? Z[j] - zi : 0.0;
        const double length2 = dx * dx + dy * dy + dz * dz;
        const double w = c * (si + S[j]) / sqrt(length2);
        row[j] = -w;
        sum += j == i ? 0.0 : w;
        shortest = j == i || length2 >= shortest ? shortest : length2;
    }
    if (!(shortest > 0.0)) return FBF_E_BAD_MESH; /* two vertices at one place */
    row[i] = sum;
    return FBF_OK;
}

static fbf_status bulk_fibers(const fbf_paper *p, int i, int d, double *row)
{
    const double norm = 2.0 * (p->NVertex - 1);
    int j;
    for (j = 1; j <= p->NVertex; j++) {
        double length, Y, w;
        fbf_status st;
        if (j == i) continue;
        if (!fbf_fiber_kept(p, i, j)) {
            row[j] = 0.0;
            continue;
        }
        length = distance(p, i, j);
        if (!(length > 0.0)) return FBF_E_BAD_MESH; /* two vertices at one place */
        if ((st = fiber_young(p, i, j, d, length, &Y)) != FBF_OK) return st;
        w = Y * (p->PerpendicularVertex[i] + p->PerpendicularVertex[j]) /
            ((p->Connections ? p->Connections[i] + p->Connections[j] : norm) * length);
        row[j] = -w;
        row[i] += w;
    }
    return FBF_OK;
}

/* Whether vertex j is on a face Shared[i][1..before-1] (so edge ij was counted already). */
static int seen_before(const fbf_paper *p, int i, int before, int j)
{
    int kk, c;
    for (kk = 1; kk < before; kk++)
        for (c = 1; c <= p->Dim; c++)
            if (p->V[c][p->Shared[i][kk]] == j) return 1;
    return 0;
}

/* Eq. 7: g_ik = gamma (|S_i| + |S_k|) / (2 |s_i - s_k|^2) for every mesh edge ik, once. */
static void surface_fibers(const fbf_paper *p, int i, double *row)
{
    int kk, c;
    for (kk = 1; kk <= p->NFacesSharingVertex[i]; kk++) {
        int face = p->Shared[i][kk];
        for (c = 1; c <= p->Dim; c++) {
            int j = p->V[c][face];
            double length, g;
            if (j == i || seen_before(p, i, kk, j)) continue;
            length = distance(p, i, j);
            g = p->gamma * (p->PerpendicularVertex[i] + p->PerpendicularVertex[j]) /
                (2.0 * length * length);
            row[j] -= g;
            row[i] += g;
        }
    }
}

fbf_status fbf__stiffness_row(const fbf_paper *p, int i, int d, double *row)
{
    const double Yd[3] = {p->Yx, p->Yy, p->Yz};
    fbf_status st;
    row[i] = 0.0;
    if (!p->Kept && !(p->FiberCutoff > 0.0) && !p->YoungLaw && !p->Connections)
        st = bulk_fibers_plain(p, i, Yd[d], row);
    else
        st = bulk_fibers(p, i, d, row);
    if (st != FBF_OK) return st;
    surface_fibers(p, i, row);
    return FBF_OK;
}

static void clear_matrix(fbf_paper *p);

void fbf__elastic_row(const fbf_paper *p, const double *K, int i, int d, double *row3)
{
    const int N = p->NVertex, n3 = 3 * N;
    const double *k = K + (size_t)(i - 1 + d * N) * (size_t)n3;
    int c;
    for (c = 0; c < n3; c++) row3[1 + c] = k[c];
    surface_fibers(p, i, row3 + d * N);
}

fbf_status fbf__matrix_A_elastic(fbf_paper *p, const double *K)
{
    const int N = p ? p->NVertex : 0;
    int i, d, r;
    if (!p || !K || p->Dim != 3 || !p->Shared || !p->Shared[1]) return FBF_E_INVALID_ARGUMENT;
    if (!fbf__is_finite(p->gamma) || !fbf__is_finite(p->FixedDiagonal)) return FBF_E_NOT_FINITE;
    if (!p->A && !(p->A = fbf_matrix_alloc(p->n, &p->allocator))) return FBF_E_NOMEM;
    clear_matrix(p);
    for (i = 1; i <= N; i++) {
        const double S[3] = {p->PerpendicularVertexX[i], p->PerpendicularVertexY[i],
                             p->PerpendicularVertexZ[i]};
        for (d = 0; d < 3; d++) {
            fbf__elastic_row(p, K, i, d, p->A[i + d * N]);
            p->A[i + d * N][p->n] = -S[d]; /* Eq. 3-4: the pressure P S_i */
            p->A[p->n][i + d * N] = S[d];  /* Eq. 5: the volume kept */
        }
    }
    for (r = 1; r < p->n; r++)
        if (p->Fixed[r]) p->A[r][r] = p->FixedDiagonal;
    return FBF_OK;
}

int fbf__plain_fibers(const fbf_paper *p)
{
    return p->Dim == 3 && !p->Kept && !(p->FiberCutoff > 0.0) && !p->YoungLaw && !p->Connections;
}

fbf_status fbf__lower_rows_plain(const fbf_paper *p, int d, double *const *L, double *sum)
{
    const double Yd[3] = {p->Yx, p->Yy, p->Yz};
    const int N = p->NVertex;
    const weight_kernels k = pick_weights();
    int i, kk, c;
    for (i = 1; i <= N; i++) sum[i] = 0.0;
    for (i = 1; i <= N; i++) {
        const weight_args a = weights_about(p, i, Yd[d]);
        sum[i] += k.scatter(&a, 1, i, L[i], sum); /* each pair once: both diagonals */
        for (kk = 1; kk <= p->NFacesSharingVertex[i]; kk++) /* Eq. 7, each edge once */
            for (c = 1; c <= 3; c++) {
                const int face = p->Shared[i][kk], j = p->V[c][face];
                double length, g;
                if (j >= i || seen_before(p, i, kk, j)) continue;
                length = distance(p, i, j);
                g = p->gamma * (p->PerpendicularVertex[i] + p->PerpendicularVertex[j]) /
                    (2.0 * length * length);
                L[i][j] -= g;
                sum[i] += g;
                sum[j] += g;
            }
    }
    for (i = 1; i <= N; i++) {
        if (!(sum[i] > 0.0) || !fbf__is_finite(sum[i])) return FBF_E_BAD_MESH;
        L[i][i] = sum[i];
    }
    return FBF_OK;
}

static void clear_matrix(fbf_paper *p)
{
    int r, c;
    for (r = 1; r <= p->n; r++)
        for (c = 1; c <= p->n; c++) p->A[r][c] = 0.0;
}

static fbf_status check_constants(const fbf_paper *p)
{
    const double c[5] = {p->Yx, p->Yy, p->Yz, p->gamma, p->FixedDiagonal};
    int k;
    for (k = 0; k < 5; k++)
        if (!fbf__is_finite(c[k])) return FBF_E_NOT_FINITE;
    if (!(p->Yx > 0.0) || !(p->Yy > 0.0) || (p->Dim == 3 && !(p->Yz > 0.0)) || p->gamma < 0.0 ||
        !(p->FixedDiagonal > 0.0))
        return FBF_E_INVALID_ARGUMENT;
    if (p->YoungLaw && (!p->X0 || !p->Y0 || (p->Dim == 3 && !p->Z0))) return FBF_E_INVALID_ARGUMENT;
    return FBF_OK;
}

fbf_status fbf_matrix_A(fbf_paper *p)
{
    const int N = p ? p->NVertex : 0;
    fbf_status st;
    int i, d, r;
    if (!p || !p->X || !p->Shared || !p->Shared[1]) return FBF_E_INVALID_ARGUMENT;
    if ((st = check_constants(p)) != FBF_OK) return st;
    if (!p->A && !(p->A = fbf_matrix_alloc(p->n, &p->allocator))) return FBF_E_NOMEM;
    clear_matrix(p);
    for (i = 1; i <= N; i++) {
        const double S[3] = {p->PerpendicularVertexX[i], p->PerpendicularVertexY[i],
                             p->PerpendicularVertexZ[i]};
        for (d = 0; d < p->Dim; d++) {
            /* Row i + dN, columns dN + 1 .. dN + N: the K_d block (docs/method.md, Eq. 11). */
            if ((st = fbf__stiffness_row(p, i, d, p->A[i + d * N] + d * N)) != FBF_OK) return st;
            p->A[i + d * N][p->n] = -S[d]; /* Eq. 3-4: the fluid pushes with P S_i */
            p->A[p->n][i + d * N] = S[d];  /* Eq. 5: sum S_i . u_i = 0 */
        }
    }
    /* Boundary conditions: the paper makes A_ii of a fixed unknown large (10^9). */
    for (r = 1; r < p->n; r++)
        if (p->Fixed[r]) p->A[r][r] = p->FixedDiagonal;
    return FBF_OK;
}

static double depth(const fbf_paper *p, double *const x[3], const double a[3], int i)
{
    return a[0] * x[0][i] + a[1] * x[1][i] + (p->Dim == 3 ? a[2] * x[2][i] : 0.0);
}

void fbf__add_pressure_load(const fbf_paper *p, const double a[3], const double *a_old,
                            double rho, double *B)
{
    fbf__add_pressure_change(p, a, a_old, rho, rho, B);
}

void fbf__add_pressure_change(const fbf_paper *p, const double a[3], const double *a_old,
                              double rho, double rho_old, double *B)
{
    double *const x[3] = {p->X, p->Y, p->Z};
    double *const S[3] = {p->PerpendicularVertexX, p->PerpendicularVertexY,
                          p->PerpendicularVertexZ};
    fbf__add_pressure_change_of(p, x, S, a, a_old, rho, rho_old, B);
}

void fbf__add_pressure_change_of(const fbf_paper *p, double *const x[3], double *const S[3],
                                 const double a[3], const double *a_old, double rho,
                                 double rho_old, double *B)
{
    static const double none[3] = {0.0, 0.0, 0.0};
    const double *b = a_old ? a_old : none;
    const int N = p->NVertex;
    double top_a = HUGE_VAL, top_b = HUGE_VAL;
    int i, d;
    /* The top vertex is the one with the smallest s . a (a points down the depth). */
    for (i = 1; i <= N; i++) {
        const double ha = depth(p, x, a, i), hb = depth(p, x, b, i);
        top_a = ha < top_a ? ha : top_a;
        top_b = hb < top_b ? hb : top_b;
    }
    for (i = 1; i <= N; i++) {
        /* rho |a| h_i of Eq. 4, new minus old; with one density, rho times the difference of
         * the depths (the bits of 0.3.0) */
        const double h = depth(p, x, a, i) - top_a, h_old = depth(p, x, b, i) - top_b;
        const double pressure = rho == rho_old ? rho * (h - h_old) : rho * h - rho_old * h_old;
        for (d = 0; d < p->Dim; d++) B[i + d * N] += pressure * S[d][i];
    }
}

fbf_status fbf_vector_B(fbf_paper *p)
{
    const int N = p ? p->NVertex : 0;
    double dir[3], len;
    int i;
    if (!p || !p->X || !p->B) return FBF_E_INVALID_ARGUMENT;
    dir[0] = p->GravityX;
    dir[1] = p->GravityY;
    dir[2] = p->Dim == 3 ? p->GravityZ : 0.0;
    len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (!fbf__is_finite(p->gd) || !fbf__is_finite(len)) return FBF_E_NOT_FINITE;
    if (p->gd != 0.0 && !(len > 0.0)) return FBF_E_INVALID_ARGUMENT;
    for (i = 1; i <= N; i++) {
        p->B[i] = p->ForceX[i];
        p->B[i + N] = p->ForceY[i];
        if (p->Dim == 3) p->B[i + 2 * N] = p->ForceZ[i];
    }
    p->B[p->n] = 0.0;
    if (p->gd != 0.0) {
        int d;
        for (d = 0; d < 3; d++) dir[d] /= len;
        fbf__add_pressure_load(p, dir, NULL, p->gd, p->B);
    }
    for (i = 1; i <= p->n; i++)
        if (!fbf__is_finite(p->B[i])) return FBF_E_NOT_FINITE;
    return FBF_OK;
}
