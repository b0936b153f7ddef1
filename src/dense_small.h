/* Small dense solvers for the rows held on the factor (fixes as constraints, contacts): the
 * k x k matrices C H C^T of a few dozen rows, row-major. One copy of each, shared by
 * src/constraints.c and src/contact.c. */
#ifndef FBF_DENSE_SMALL_H
#define FBF_DENSE_SMALL_H

#include <math.h>

/* a . b over n entries, in four interleaved sums: the factor's inner products are its cost
 * (a contact block of 150 rows: 0.5 M of them), and one running sum waits on each add. */
static inline double fbf__dot4(const double *a, const double *b, int n)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int k = 0;
    for (; k + 4 <= n; k += 4) {
        s0 += a[k] * b[k], s1 += a[k + 1] * b[k + 1];
        s2 += a[k + 2] * b[k + 2], s3 += a[k + 3] * b[k + 3];
    }
    for (; k < n; k++) s0 += a[k] * b[k];
    return (s0 + s1) + (s2 + s3);
}

/* M = L L^T for the symmetric m x m M (its lower triangle read), L's lower triangle written (L
 * may be M: in place). 0 when a pivot is not above relative_floor times M's largest diagonal
 * (0: not positive), i.e. M is not positive definite to that margin. */
static inline int fbf__spd_factor(const double *M, int m, double *L, double relative_floor)
{
    double scale = 0.0, floor;
    int i, j;
    for (i = 0; i < m; i++) scale = fmax(scale, fabs(M[i * m + i]));
    floor = relative_floor * scale;
    for (i = 0; i < m; i++)
        for (j = 0; j <= i; j++) {
            const double s = M[i * m + j] - fbf__dot4(L + (size_t)i * m, L + (size_t)j * m, j);
            if (i == j) {
                if (!(s > floor)) return 0;
                L[i * m + i] = sqrt(s);
            } else {
                L[i * m + j] = s / L[j * m + j];
            }
        }
    return 1;
}

/* x = (L L^T)^-1 r with L from fbf__spd_factor (x may be r). */
static inline void fbf__spd_solve(const double *L, int m, const double *r, double *x)
{
    int i, k;
    for (i = 0; i < m; i++) /* L y = r, then L^T x = y */
        x[i] = (r[i] - fbf__dot4(L + (size_t)i * m, x, i)) / L[i * m + i];
    for (i = m - 1; i >= 0; i--) {
        double s = x[i];
        for (k = i + 1; k < m; k++) s -= L[k * m + i] * x[k];
        x[i] = s / L[i * m + i];
    }
}

/* Gaussian elimination with partial pivoting of the n x n system A z = b in place (z into b, A
 * destroyed); 0 when a pivot is below 1e-13 of A's largest entry (singular to rounding). For the
 * indefinite saddle systems. */
static inline int fbf__dense_solve(double *A, int n, double *b)
{
    double scale = 0.0;
    int i, j, k;
    for (i = 0; i < n * n; i++) scale = fmax(scale, fabs(A[i]));
    for (k = 0; k < n; k++) {
        int p = k;
        for (i = k + 1; i < n; i++)
            if (fabs(A[i * n + k]) > fabs(A[p * n + k])) p = i;
        if (!(fabs(A[p * n + k]) > 1e-13 * scale)) return 0;
        if (p != k) {
            double t = b[p];
            b[p] = b[k], b[k] = t;
            for (j = 0; j < n; j++) t = A[p * n + j], A[p * n + j] = A[k * n + j], A[k * n + j] = t;
        }
        for (i = k + 1; i < n; i++) {
            const double l = A[i * n + k] / A[k * n + k];
            for (j = k; j < n; j++) A[i * n + j] -= l * A[k * n + j];
            b[i] -= l * b[k];
        }
    }
    for (k = n - 1; k >= 0; k--) {
        for (j = k + 1; j < n; j++) b[k] -= A[k * n + j] * b[j];
        b[k] /= A[k * n + k];
    }
    return 1;
}

#endif
