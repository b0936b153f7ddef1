/* The elastic model's stiffness (src/elastic.c): a homogeneous, isotropic, linearly elastic solid
 * bounded by the body's triangles, by collocation boundary elements (docs/method.md, "The elastic
 * model"; ../shared/design/elastic.md has the kernels and identities).
 *
 * Displacements u and tractions t are linear on each flat triangle (vertex values, the same
 * unknowns as the fiber model's), collocated at the vertices:
 *     H u = G t,   H = c + PV int T phi,  G = int U phi   (Kelvin's solution, U and T)
 * and the nodal forces are F = M t with M the surface's consistent mass matrix (int phi_i phi_j).
 * The stiffness is K = M G^-1 H, made symmetric, (K + K^T) / 2, and with the six rigid motions
 * projected out of both sides, P K P (the continuum's K is symmetric and has exactly those six
 * null vectors: projecting drops discretisation error only, and makes a rigid motion of the
 * supports move the body rigidly with no reaction, to rounding).
 *
 * At nu = 0.5, G is singular in the continuum (a uniform pressure t = n moves nothing): G is
 * completed by a rank-one term along the vertex normals, G + beta nu (M nu)^T / |Gamma|, which
 * makes it regular and leaves every traction that a volume-keeping displacement needs unchanged
 * but for a uniform pressure (the pressure unknown of the body's system carries that; the
 * volume row keeps u volume-preserving, as in the fiber model).
 *
 * Integration: far triangles by a 7-point rule of degree 5, triangles near the collocation point
 * split into four until the point is 2.5 longest edges from each part's centroid (at most 6
 * levels); the triangles at the collocation vertex by a Duffy (collapsed square) transformation
 * about it, 8 x 8 Gauss points (its Jacobian s cancels U's 1/r: a smooth integrand); there T's
 * 1/r^2 part has dr/dn = 0 (the triangle is flat), and its (1 - 2 nu) part is O(1) after the
 * transformation for the two other vertices' shape functions; the collocation vertex's own
 * coefficient (the free term c with the strongly singular part) comes from the rigid-translation
 * identity: each 3 x 3 diagonal block of H is minus the sum of its row's other blocks. */
#ifndef FBF_ELASTIC_H
#define FBF_ELASTIC_H

#include "fiberfluid.h"

typedef struct fbf__elastic_report {
    double asymmetry; /* |K - K^T|_F / |K + K^T|_F of M G^-1 H before it was made symmetric */
    double rigid;     /* |K r|_F / (|K|_F |r|) over the six rigid motions r, before projecting */
    double seconds;   /* assembly and solve */
} fbf__elastic_report;

/* K (n x n, n = 3N, row-major, unknown (i, d) at i + d N with i 0-based: the paper's order) of
 * the solid of modulus E and Poisson ratio nu (0 <= nu <= 0.5) bounded by positions (3N, 0-based
 * xyz) and triangles (3F, 0-based, counter-clockwise from outside). *out is allocated with a
 * and freed with fbf__free. FBF_E_NOMEM, FBF_E_SINGULAR (G not invertible: a degenerate
 * surface), FBF_E_NOT_FINITE. */
fbf_status fbf__elastic_stiffness(int N, const double *positions, int F, const int *triangles,
                                  double E, double nu, const fbf_allocator *a, double **out,
                                  fbf__elastic_report *report);

/* Kelvin's fundamental solution at r = y - x (not 0), outward normal n at y, shear modulus mu:
 * U[3][3] (displacement at y for a unit force at x) and T[3][3] (its traction on n). */
void fbf__kelvin(const double r[3], const double n[3], double mu, double nu, double U[3][3],
                 double T[3][3]);

#endif
