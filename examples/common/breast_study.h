/* The paper's breast study (Eq. 9) on a generated dome: compress by raising the acceleration
 * toward the chest wall to 10 in n steps, decompress in n steps back to 0, and measure how far
 * the vertices end from where they started. Public API only; shared by examples/breast.c and
 * the test suite. */
#ifndef FBF_EXAMPLE_BREAST_STUDY_H
#define FBF_EXAMPLE_BREAST_STUDY_H

#include <fiberfluid.h>

/* The study's parameters (SI units: m, N, Pa, kg/m^3, m/s^2). */
typedef struct breast_params {
    int segments, rings;    /* dome resolution: 18 x 6 gives 396 triangles */
    double radius, height;  /* of the dome on the chest wall */
    double young;           /* Y of Eq. 6, Pa */
    double surface_tension; /* gamma of Eq. 7, N/m */
    double density;         /* rho, kg/m^3 */
    double gravity;         /* final acceleration toward the chest wall, m/s^2 */
    int paper_scheme;       /* 1: the paper's scheme (linearised volume row, Euler steps, 10^9
                               penalty, a factorization per nonlinear increment); 0 (default):
                               fiberfluid's (exact volume, midpoint steps, exact fixes) */
} breast_params;

breast_params breast_default_params(void);

/* Runs compression and decompression with n increments each. residual: Eq. 9, the mean of
 * |s_final - s_initial| over the vertices divided by the rest bounding-box diagonal.
 * compressed (may be NULL): 3 * vertex_count doubles receiving the compressed shape.
 * mesh (may be NULL): receives the dome (caller frees with fbf_mesh_free).
 * max_displacement (may be NULL): largest |u| of the compressed shape. */
fbf_status breast_study(const breast_params *prm, int n, double *residual, fbf_mesh *mesh,
                        double **compressed, double *max_displacement);

#endif
