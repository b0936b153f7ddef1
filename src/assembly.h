/* The assembly internals behind fbf_matrix_A and fbf_vector_B (src/assembly.c), shared with the
 * solvers and the step. */
#ifndef FBF_ASSEMBLY_H
#define FBF_ASSEMBLY_H

#include "fiberfluid.h"

#include <stddef.h>

struct fbf_paper;
/* B[i + d N] += rho * (h_i(a) - h_i(a_old)) * S_i,d with h_i(a) = a . s_i - min_j a . s_j, the
 * change of the hydrostatic pressure of Eq. 4 from acceleration a_old (NULL: none) to a (|a|
 * included, not normalised), in one pass for both. */
void fbf__add_pressure_load(const struct fbf_paper *p, const double a[3], const double *a_old,
                            double rho, double *B);
/* The same from density rho_old at a_old to rho at a: B[i + d N] += (rho h_i(a) - rho_old
 * h_i(a_old)) S_i,d (fbf_body_set_density: the hydrostatic load is the product of the two, and
 * both move over a step). With rho == rho_old it is fbf__add_pressure_load to the bit. */
void fbf__add_pressure_change(const struct fbf_paper *p, const double a[3], const double *a_old,
                              double rho, double rho_old, double *B);
/* The same with the depths and S_i of the shape x[d][1..N], S[d][1..N] (linear mode's rest
 * shape) instead of p's current ones. */
void fbf__add_pressure_change_of(const struct fbf_paper *p, double *const x[3],
                                 double *const S[3], const double a[3], const double *a_old,
                                 double rho, double rho_old, double *B);

/* Row i of the stiffness block K_d (d = 0, 1, 2 for x, y, z) without boundary conditions:
 * row[j] = -(w^d_ij + g_ij) for j != i (Eq. 6-7) and row[i] = the sum of the weights, for
 * j in 1..NVertex (every entry is written). FBF_E_BAD_MESH for two vertices at one place. */
fbf_status fbf__stiffness_row(const struct fbf_paper *p, int i, int d, double *row);

/* The elastic model's row (i, d) over every axis, row3[1..3N] at j + e N (every entry written):
 * its K (3N x 3N row-major, src/elastic.h) plus the surface tension's Eq. 7 in the d block (the
 * membrane on the solid). */
void fbf__elastic_row(const struct fbf_paper *p, const double *K, int i, int d, double *row3);
/* fbf_matrix_A for the elastic model: its rows (fbf__elastic_row), the pressure column and the
 * volume row of Eq. 3-5 (the volume kept as in the fiber model), A_rr = FixedDiagonal for each
 * fixed unknown. */
fbf_status fbf__matrix_A_elastic(struct fbf_paper *p, const double *K);

/* Every pair has a fiber of constant Y_d (3D, no cutoff, culling or strain law): the case
 * fbf__lower_rows_plain assembles. */
int fbf__plain_fibers(const struct fbf_paper *p);
/* The lower triangle of K_d (rows L[1..N], columns 1..i) without boundary conditions in the
 * plain case, each weight computed once (half the work of N fbf__stiffness_row calls, the same
 * entries to rounding); sum[1..N] scratch. FBF_E_BAD_MESH for a row that is not positive
 * (two vertices at one place give an infinite weight). */
fbf_status fbf__lower_rows_plain(const struct fbf_paper *p, int d, double *const *L, double *sum);

/* fbf_count_connections that names what failed in err (0-based vertex numbers, as the host
 * API's messages): the vertex left without bulk fibers by the cutoff or the culling. */
fbf_status fbf__count_connections(struct fbf_paper *p, char *err, size_t size);

#endif
