/* Inverted triangles and runaway vertices after an increment (step_checks.h). */
#include "step_checks.h"

#include "common.h"
#include "vec3.h"

#include <math.h>

/* The face other than k whose edge runs b -> a (the partner of edge a -> b of k), or -1. */
static int partner(const fbf_paper *p, int k, int a, int b)
{
    int kk;
    for (kk = 1; kk <= p->NFacesSharingVertex[a]; kk++) {
        const int f = p->Shared[a][kk];
        int e;
        if (f == k) continue;
        for (e = 1; e <= 3; e++)
            if (p->V[e][f] == b && p->V[e % 3 + 1][f] == a) return f - 1;
    }
    return -1;
}

fbf_status fbf__face_neighbours(const fbf_paper *p, const fbf_allocator *a, int **out)
{
    int *n = fbf__calloc(a, 3 * (size_t)p->NFaces, sizeof *n);
    int k, e;
    *out = n;
    if (!n) return FBF_E_NOMEM;
    for (k = 1; k <= p->NFaces; k++)
        for (e = 0; e < 3; e++) {
            n[3 * (k - 1) + e] = partner(p, k, p->V[e + 1][k], p->V[(e + 1) % 3 + 1][k]);
            if (n[3 * (k - 1) + e] < 0) return FBF_E_BAD_MESH;
        }
    return FBF_OK;
}

static void area_vector(double *const A[3], int k, double out[3])
{
    out[0] = A[0][k];
    out[1] = A[1][k];
    out[2] = A[2][k];
}

/* A_k . sum over the edge neighbours j of A_j / |A_j| (1-based k, 0-based neighbours) > 0: the
 * face points with its neighbours on the whole. <= 0 is a fold: the face lies flipped over
 * toward its neighbours (a kink against one neighbour, as at a clamped edge, is not). */
static int with_neighbours(double *const A[3], const int *nbr, int k)
{
    double own[3], sum[3] = {0.0, 0.0, 0.0};
    int e, d;
    area_vector(A, k, own);
    for (e = 0; e < 3; e++) {
        double n[3], len;
        area_vector(A, nbr[3 * (k - 1) + e] + 1, n);
        len = fbf__vec3_norm(n);
        for (d = 0; d < 3; d++) sum[d] += n[d] / len; /* faces have area: checked before */
    }
    return fbf__vec3_dot(own, sum) > 0.0;
}

/* own . sum of the three neighbours' unit normals (unit[d][j]) > 0: with_neighbours on
 * normals made unit once per face. */
static int with_unit_neighbours(double *const A[3], double *const unit[3], const int *nbr, int k)
{
    double own[3], sum[3] = {0.0, 0.0, 0.0};
    int e, d;
    area_vector(A, k, own);
    for (e = 0; e < 3; e++) {
        const int j = nbr[3 * (k - 1) + e] + 1;
        for (d = 0; d < 3; d++) sum[d] += unit[d][j];
    }
    return fbf__vec3_dot(own, sum) > 0.0;
}

int fbf__first_inverted_face(const fbf_paper *p, const int *neighbours, double *const start[3],
                             double *const unit[3])
{
    double *const now[3] = {p->PerpendicularFaceX, p->PerpendicularFaceY,
                            p->PerpendicularFaceZ};
    int k, d;
    for (d = 0; d < 3; d++) /* faces have area: checked before */
        for (k = 1; k <= p->NFaces; k++) unit[d][k] = now[d][k] / p->PerpendicularFace[k];
    for (k = 1; k <= p->NFaces; k++) {
        double a[3], b[3];
        area_vector(now, k, a);
        area_vector(start, k, b);
        if (!(fbf__vec3_dot(a, b) > 0.0)) return k; /* turned over within the increment */
        if (!with_unit_neighbours(now, unit, neighbours, k) &&
            with_neighbours(start, neighbours, k))
            return k; /* folded against its neighbours */
    }
    return 0;
}

int fbf__furthest_moved(const fbf_paper *p, double *const start[3], double *moved)
{
    const double *s[3] = {p->X, p->Y, p->Z};
    double worst = -1.0;
    int i, d, at = 1;
    for (i = 1; i <= p->NVertex; i++) {
        double r2 = 0.0;
        for (d = 0; d < 3; d++) r2 += (s[d][i] - start[d][i]) * (s[d][i] - start[d][i]);
        if (!(r2 <= worst)) {
            worst = r2;
            at = i;
        }
    }
    *moved = sqrt(worst);
    return at;
}
