/*
 * The paper layer: the routines of Sardinha et al. (2016) under their own names, on the paper's
 * 1-based arrays. Index 0 of every array is allocated and unused, so a reader can follow the
 * paper's listings line by line:
 *
 *   X[1..NVertex], Y[..], Z[..]            vertex positions s_i
 *   V[1..3][1..NFaces]                      vertex numbers (1..NVertex) of each face, CCW outside
 *   u[i], u[i+N], u[i+2N], u[3N+1]          x, y, z displacement of vertex i, and the pressure P
 *   A[1..3N+1][1..3N+1], B[1..3N+1]         the system A.u = B (Eq. 4-7)
 *
 * In the 2D mode (Dim = 2, the paper's rectangle) a face is a polygon edge V[1][k] -> V[2][k]
 * (counter-clockwise), Z is unused, and the unknowns are u[i], u[i+N], u[2N+1] = P.
 * Everywhere below "n" is the number of unknowns, Dim*NVertex + 1.
 *
 * Typical sequence (the paper's "matrix solution" section):
 *   fbf_paper_init -> fill X, Y, Z, V, constants, Fixed -> fbf_vector_A -> fbf_neighborhoods ->
 *   fbf_vector_S -> fbf_matrix_A -> fbf_lu_decompose -> { fbf_vector_B -> fbf_lu_backsubstitute }*
 */
#ifndef FIBERFLUID_PAPER_H
#define FIBERFLUID_PAPER_H

#include "../fiberfluid.h"

/* The paper's default for a fixed degree of freedom: its diagonal element becomes 10^9. */
#define FBF_PAPER_FIXED_DIAGONAL 1e9

/* The paper's arrays and constants under its names, 1-based (made by fbf_paper_init). */
typedef struct fbf_paper {
    /* Sizes (set by fbf_paper_init). */
    int Dim;       /* 3, or 2 for polygons */
    int NVertex;   /* N */
    int NFaces;    /* N' */
    int n;         /* Dim*N + 1 unknowns */

    /* Input geometry (caller fills). */
    double *X, *Y, *Z;   /* [1..NVertex]; Z unused in 2D */
    int *V[4];           /* V[1..Dim][1..NFaces] (V[3] is NULL in 2D); V[0] is NULL */

    /* vector_A outputs: face area vectors A_k = (s_b - s_a) x (s_c - s_a) / 2. */
    double *PerpendicularFaceX, *PerpendicularFaceY, *PerpendicularFaceZ; /* [1..NFaces] */
    double *PerpendicularFace;                                            /* |A_k| */
    double AreaFacesTotal;                                                /* sum |A_k| */

    /* neighborhoods outputs: Shared[i][kk], kk = 1..NFacesSharingVertex[i]. */
    int **Shared;               /* [1..NVertex][1..NFacesSharingVertex[i]] */
    int *NFacesSharingVertex;   /* [1..NVertex] */

    /* vector_S outputs: vertex area vectors S_i (Eq. 1-2). */
    double *PerpendicularVertexX, *PerpendicularVertexY, *PerpendicularVertexZ; /* [1..NVertex] */
    double *PerpendicularVertex;                                                /* |S_i| */
    double AreaVertexTotal;                                                     /* sum |S_i| */

    /* Material and boundary conditions (caller fills; read by matrix_A). */
    double Yx, Yy, Yz;          /* Young's modulus of the bulk fibers per direction (Eq. 6) */
    double gamma;               /* surface tension of the edge fibers (Eq. 7) */
    int *Fixed;                 /* [1..n]: nonzero fixes that unknown (Fixed[n] is ignored) */
    double FixedDiagonal;       /* A_ii of a fixed unknown; FBF_PAPER_FIXED_DIAGONAL by default */
    /* Optional strain law (nonlinear mode): Y of fiber ij = YoungLaw(Y_d, strain_ij, YoungUser)
     * with strain_ij = |s_i - s_j| / |r_i - r_j| - 1 against the rest positions X0, Y0, Z0. */
    fbf_young_law YoungLaw;
    void *YoungUser;
    const double *X0, *Y0, *Z0; /* [1..NVertex]; required when YoungLaw is set */
    /* Optional sparsity (an extension of the paper): FiberCutoff > 0 leaves out every bulk fiber
     * longer than it (measured on X0, Y0, Z0 when set, else on X, Y, Z). Connections[1..N], when
     * set, replaces Eq. 6's N-1 by the fiber's effective connection count, (c_i + c_j) / 2 with
     * c_i the fibers kept at i: one count per fiber, so A stays symmetric. fbf_count_connections
     * fills it. */
    double FiberCutoff;
    int *Connections;
    /* Optional kept-fiber set of a concave object (docs/method.md, "Concave objects"): a bitset of
     * NVertex^2 bits, fiber i-j kept when bit (i-1)*NVertex + (j-1) is set (least significant bit
     * first in each byte; both orders set). NULL keeps every fiber (the convex case). */
    const unsigned char *Kept;

    /* Loads (caller fills; read by vector_B). */
    double *ForceX, *ForceY, *ForceZ; /* [1..NVertex] contact forces F_i (zeroed by init) */
    double gd;                  /* rho * |a| */
    double GravityX, GravityY, GravityZ; /* direction of a (normalised by vector_B); default -z */

    /* The system. A[i] points to row i; A[i][j] for i, j in 1..n. */
    double **A;
    double *B;                  /* [1..n] */
    int *indx;                  /* [1..n] row permutation from fbf_lu_decompose */

    fbf_allocator allocator;    /* what fbf_paper_init allocated with */
} fbf_paper;

/* Allocates every array above for Dim (2 or 3), NVertex (>= Dim+1) and NFaces (>= Dim+1), zeroed,
 * with Yx = Yy = Yz = 1, gamma = 0, gd = 0, gravity direction -z (2D: -y), FixedDiagonal = 1e9.
 * allocator: NULL for malloc/free. On failure nothing stays allocated. */
FBF_API fbf_status fbf_paper_init(fbf_paper *p, int Dim, int NVertex, int NFaces,
                                  const fbf_allocator *allocator);
/* fbf_paper_init for Dim = 3 from 0-based arrays (as in fbf_mesh or fbf_body_def): X[i+1] =
 * positions[3i], V[c+1][k+1] = triangles[3k+c] + 1. Indices are checked by fbf_vector_A. */
FBF_API fbf_status fbf_paper_init_mesh(fbf_paper *p, int vertex_count, const double *positions,
                                       int triangle_count, const int *triangles,
                                       const fbf_allocator *allocator);
/* Releases what fbf_paper_init allocated and zeroes *p. */
FBF_API void fbf_paper_free(fbf_paper *p);

/* Face area vectors and AreaFacesTotal. Checks V[.][k] in 1..NVertex and finite X, Y, Z;
 * FBF_E_BAD_MESH for a face of zero area. */
FBF_API fbf_status fbf_vector_A(fbf_paper *p);
/* Shared and NFacesSharingVertex from V. FBF_E_BAD_MESH for a vertex no face uses. */
FBF_API fbf_status fbf_neighborhoods(fbf_paper *p);
/* Vertex area vectors S_i = C * sum_{k at i} A_k with C = sum|A_k| / sum|sum_{k at i} A_k|
 * (Eq. 1-2), so sum |S_i| = sum |A_k|. Needs vector_A and neighborhoods. */
FBF_API fbf_status fbf_vector_S(fbf_paper *p);
/* The dense matrix A: bulk fibers (Eq. 6), surface fibers along mesh edges (Eq. 7), the pressure
 * column -S_i,d (Eq. 3-4), the volume row S_i,d (Eq. 5), then A_rr = FixedDiagonal for every
 * fixed unknown r. Needs vector_S. */
FBF_API fbf_status fbf_matrix_A(fbf_paper *p);
/* Connections[i] = the number of bulk fibers kept at vertex i (all N-1 without a cutoff).
 * Allocates p->Connections on first use. FBF_E_BAD_MESH when a vertex keeps none. */
FBF_API fbf_status fbf_count_connections(fbf_paper *p);
/* Whether the bulk fiber between vertices i and j (1-based, i != j) is kept: by Kept and by
 * FiberCutoff. */
FBF_API int fbf_fiber_kept(const fbf_paper *p, int i, int j);
/* B_i,d = F_i,d + gd * h_i * S_i,d with h_i = (s_i - s_top) . a_hat (Eq. 4); B[n] = 0.
 * Needs vector_S. */
FBF_API fbf_status fbf_vector_B(fbf_paper *p);

/* In-place LU with partial pivoting of a[1..n][1..n] (rows a[1..n], each of n+1 doubles with
 * column 0 unused): on return a holds L (unit diagonal, below) and U (on and above), indx[1..n]
 * the row swapped with row i at step i, and *d (may be NULL) = +1 or -1, the permutation's sign.
 * FBF_E_SINGULAR when a pivot is 0 or at most n*eps*max|a[.][j]| (its column as it stands, so
 * unknowns of different scales are judged apart), FBF_E_NOT_FINITE for a NaN or
 * infinite entry; the factorization is then incomplete and a must be rebuilt. Blocked for cache.
 * Rows may live anywhere; fbf_lu_decompose is fastest when they are one contiguous block. */
FBF_API fbf_status fbf_lu_decompose(double **a, int n, int *indx, double *d);
/* Solves a.x = b in place (b[1..n] becomes x) with the factors of fbf_lu_decompose; the factors
 * are not modified, so any number of right-hand sides may follow one decomposition. */
FBF_API fbf_status fbf_lu_backsubstitute(double *const *a, int n, const int *indx, double *b);

/* Solves the paper's system for B (after fbf_vector_S and fbf_vector_B, with Fixed set) by any
 * of the host API's solvers, in place: B[1..n] becomes u and B[n] the pressure P. DENSE_LU with
 * FBF_BC_PENALTY is exactly fbf_matrix_A + fbf_lu_decompose + fbf_lu_backsubstitute; BLOCK and
 * SPARSE eliminate P and factor each K_d by Cholesky; ELIMINATE imposes u = 0 on fixed unknowns
 * exactly. Builds and frees its factors in the call. */
FBF_API fbf_status fbf_paper_solve(fbf_paper *p, fbf_solver solver, fbf_bc bc);

/* Allocates an n x n 1-based matrix: n+1 row pointers into one zeroed block, rows of equal
 * stride (n+1 rounded up to a multiple of 8 doubles) with a[i][1] 64-byte aligned for i >= 1,
 * row 0 and column 0 unused. Free with fbf_matrix_free. */
FBF_API double **fbf_matrix_alloc(int n, const fbf_allocator *allocator);
FBF_API void fbf_matrix_free(double **a, const fbf_allocator *allocator);

#endif /* FIBERFLUID_PAPER_H */
