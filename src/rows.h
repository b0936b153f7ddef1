/* Rows held on the factor in hand (src/rows.c): linear constraints on the factor's solution, each
 * a direction c_r at one vertex, of three kinds (docs/contact.md):
 *   FIX   an axis fixed since the factor was made (src/constraints.c): bilateral, c_r = e_axis;
 *   STICK a tangent of a vertex stuck to a sticking tool (src/contact.c): bilateral;
 *   PUSH  a tool's normal at a vertex (src/contact.c): unilateral, its force >= 0.
 * Which rows there are, and which hold, is their owners' business; what the rows need of the
 * factor is here, once: the compliance W = C H C^T, the response H C^T x to forces on the rows,
 * and the volume Newton's direction with the rows held, all from the response columns
 * (src/columns.c). */
#ifndef FBF_ROWS_H
#define FBF_ROWS_H

#include "step_ctx.h"

typedef enum fbf__row_kind { FBF__ROW_FIX, FBF__ROW_STICK, FBF__ROW_PUSH } fbf__row_kind;

/* k rows: row r is the direction dir[3r .. 3r+2] at vertex vertex[r] (1-based). axis[r] is its
 * axis when it is one (FIX rows: their entries are read, not summed from products with zeros),
 * -1 otherwise; axis NULL: every row a general direction. */
typedef struct fbf__rows {
    int k;
    const int *vertex;
    const double *dir;
    const int *axis;
} fbf__rows;

/* W[i k + j] = c_i . H c_j for every row i: column j of C H C^T. */
fbf_status fbf__rows_w_column(fbf__step_ctx *ctx, const fbf__rows *r, int j, double *W);
/* u[1..n] += sum_r x_r H c_r (a row with x_r = 0 adds nothing). */
fbf_status fbf__rows_add(fbf__step_ctx *ctx, const fbf__rows *r, const double *x, double *u);
/* acc[1..n] += H (f e_v): the response to a force f on vertex v (1-based). */
fbf_status fbf__rows_add_force(fbf__step_ctx *ctx, int v, const double f[3], double *acc);
/* z[r] = c_r . Z at the row's vertex: the rows' motion under a unit pressure increment. */
void fbf__rows_pressure(const fbf__step_ctx *ctx, const fbf__rows *r, double *z);
/* The forces mu[0..m-1] on m held rows that keep them still under a unit pressure increment
 * with the volume row released: (W + z z^T / SZ) mu = -z, by Sherman-Morrison on W's Cholesky
 * factor L (fbf__spd_factor): mu = -SZ / (SZ + z . y) y, y = W^-1 z. mu must not be z. Returns
 * z . mu; NaN when SZ + z . y is not positive (W not positive definite). */
double fbf__rows_volume_forces(const double *L, int m, const double *z, double SZ, double *mu);
/* The volume Newton's direction with the rows held (docs/contact.md, Eq. C5):
 * w = Z (1 + zmu / SZ) + load, load = H C^T mu (and whatever else holds with the rows, such as
 * the rigid translations of a body only tools hold). */
void fbf__rows_direction(const fbf__step_ctx *ctx, double zmu, const double *load,
                         double *const *w);

#endif
