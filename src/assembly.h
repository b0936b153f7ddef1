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

/* Row i of the stiffness block K_d (d = 0, 1, 2 for x, y, z) without boundary conditions:
 * row[j] = -(w^d_ij + g_ij) for j != i (Eq. 6-7) and row[i] = the sum of the weights, for
 * j in 1..NVertex (every entry is written). FBF_E_BAD_MESH for two vertices at one place. */
fbf_status fbf__stiffness_row(const struct fbf_paper *p, int i, int d, double *row);

/* fbf_count_connections that names what failed in err (0-based vertex numbers, as the host
 * API's messages): the vertex left without bulk fibers by the cutoff or the culling. */
fbf_status fbf__count_connections(struct fbf_paper *p, char *err, size_t size);

#endif
