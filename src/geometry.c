/* The paper's geometry routines: vector_A, neighborhoods, vector_S (Eq. 1-2). */
#include "geometry.h"

#include "fiberfluid/paper.h"
#include "common.h"
#include "vec3.h"

#include <math.h>

static int vertices_per_face(const fbf_paper *p) { return p->Dim; }

static fbf_status check_positions(const fbf_paper *p)
{
    int i;
    for (i = 1; i <= p->NVertex; i++)
        if (!fbf__is_finite(p->X[i]) || !fbf__is_finite(p->Y[i]) ||
            (p->Dim == 3 && !fbf__is_finite(p->Z[i])))
            return FBF_E_NOT_FINITE;
    return FBF_OK;
}

/* s_i gathered from the per-axis arrays (3D). */
static void position(const fbf_paper *p, int i, double out[3])
{
    out[0] = p->X[i];
    out[1] = p->Y[i];
    out[2] = p->Z[i];
}

/* 3D: A_k = (s_b - s_a) x (s_c - s_a) / 2. 2D: the edge a->b of a counter-clockwise polygon,
 * A_k = length * outward normal = (dy, -dx). */
static void face_area_vector(const fbf_paper *p, int k, double out[3])
{
    int a = p->V[1][k], b = p->V[2][k];
    double sa[3], sb[3], sc[3];
    if (p->Dim == 2) {
        out[0] = p->Y[b] - p->Y[a];
        out[1] = -(p->X[b] - p->X[a]);
        out[2] = 0.0;
        return;
    }
    position(p, a, sa);
    position(p, b, sb);
    position(p, p->V[3][k], sc);
    fbf__triangle_area_vector(sa, sb, sc, out);
}

static fbf_status check_faces(const fbf_paper *p)
{
    int k, c;
    for (k = 1; k <= p->NFaces; k++)
        for (c = 1; c <= vertices_per_face(p); c++)
            if (p->V[c][k] < 1 || p->V[c][k] > p->NVertex) return FBF_E_INVALID_ARGUMENT;
    return FBF_OK;
}

/* The loop of fbf_vector_A, for faces already checked (the body's, every step): the positions
 * are looked at only when an area fails (a NaN or an infinity there makes one fail), to tell
 * FBF_E_NOT_FINITE from a degenerate face. */
static fbf_status face_areas(fbf_paper *p, int *bad_face)
{
    int k;
    double total = 0.0;
    for (k = 1; k <= p->NFaces; k++) {
        double A[3], area;
        face_area_vector(p, k, A);
        area = fbf__vec3_norm(A);
        if (!(area > 0.0) || !fbf__is_finite(area)) {
            *bad_face = k;
            return check_positions(p) != FBF_OK ? FBF_E_NOT_FINITE : FBF_E_BAD_MESH;
        }
        p->PerpendicularFaceX[k] = A[0];
        p->PerpendicularFaceY[k] = A[1];
        p->PerpendicularFaceZ[k] = A[2];
        p->PerpendicularFace[k] = area;
        total += area;
    }
    p->AreaFacesTotal = total;
    return FBF_OK;
}

fbf_status fbf__face_areas(fbf_paper *p)
{
    int bad;
    return face_areas(p, &bad);
}

fbf_status fbf_vector_A(fbf_paper *p)
{
    fbf_status st;
    if (!p || !p->X) return FBF_E_INVALID_ARGUMENT;
    if ((st = check_faces(p)) != FBF_OK) return st;
    if ((st = check_positions(p)) != FBF_OK) return st;
    return fbf__face_areas(p);
}

/* Shared[i] are rows of one block: row i occupies NFacesSharingVertex[i] + 1 ints (its index 0
 * unused), so Shared[1] is the start of the block. */
fbf_status fbf_neighborhoods(fbf_paper *p)
{
    fbf_status st;
    int i, k, c, total = 0;
    int *block;
    if (!p || !p->X) return FBF_E_INVALID_ARGUMENT;
    if ((st = check_faces(p)) != FBF_OK) return st;
    for (i = 1; i <= p->NVertex; i++) p->NFacesSharingVertex[i] = 0;
    for (k = 1; k <= p->NFaces; k++)
        for (c = 1; c <= vertices_per_face(p); c++) p->NFacesSharingVertex[p->V[c][k]]++;
    for (i = 1; i <= p->NVertex; i++) {
        if (p->NFacesSharingVertex[i] == 0) return FBF_E_BAD_MESH;
        total += p->NFacesSharingVertex[i] + 1;
    }
    block = fbf__calloc(&p->allocator, (size_t)total, sizeof *block);
    if (!block) return FBF_E_NOMEM;
    fbf__free(&p->allocator, p->Shared[1]);
    for (i = 1; i <= p->NVertex; i++) {
        p->Shared[i] = block;
        block += p->NFacesSharingVertex[i] + 1;
        p->NFacesSharingVertex[i] = 0; /* refilled below as a cursor */
    }
    for (k = 1; k <= p->NFaces; k++)
        for (c = 1; c <= vertices_per_face(p); c++) {
            int v = p->V[c][k];
            p->Shared[v][++p->NFacesSharingVertex[v]] = k;
        }
    return FBF_OK;
}

fbf_status fbf_vector_S(fbf_paper *p)
{
    int i, kk;
    double sum_of_norms = 0.0, C;
    if (!p || !p->X || !p->Shared || !p->Shared[1]) return FBF_E_INVALID_ARGUMENT;
    for (i = 1; i <= p->NVertex; i++) {
        double sx = 0.0, sy = 0.0, sz = 0.0;
        for (kk = 1; kk <= p->NFacesSharingVertex[i]; kk++) {
            int k = p->Shared[i][kk];
            sx += p->PerpendicularFaceX[k];
            sy += p->PerpendicularFaceY[k];
            sz += p->PerpendicularFaceZ[k];
        }
        p->PerpendicularVertexX[i] = sx;
        p->PerpendicularVertexY[i] = sy;
        p->PerpendicularVertexZ[i] = sz;
        sum_of_norms += sqrt(sx * sx + sy * sy + sz * sz);
    }
    if (!(sum_of_norms > 0.0) || !fbf__is_finite(sum_of_norms)) return FBF_E_BAD_MESH;
    /* Eq. 2: C makes the vertex areas add up to the surface area. */
    C = p->AreaFacesTotal / sum_of_norms;
    p->AreaVertexTotal = 0.0;
    for (i = 1; i <= p->NVertex; i++) {
        double sx = C * p->PerpendicularVertexX[i], sy = C * p->PerpendicularVertexY[i],
               sz = C * p->PerpendicularVertexZ[i];
        p->PerpendicularVertexX[i] = sx;
        p->PerpendicularVertexY[i] = sy;
        p->PerpendicularVertexZ[i] = sz;
        p->PerpendicularVertex[i] = sqrt(sx * sx + sy * sy + sz * sz);
        p->AreaVertexTotal += p->PerpendicularVertex[i];
    }
    return FBF_OK;
}

/* The first vertex (1-based) that no face uses, or 0. */
static int lonely_vertex(const fbf_paper *p)
{
    int i;
    for (i = 1; i <= p->NVertex; i++)
        if (p->NFacesSharingVertex[i] == 0) return i;
    return 0;
}

fbf_status fbf__rest_geometry(fbf_paper *p, char *err, size_t size)
{
    fbf_status st;
    int bad = 0;
    if ((st = check_faces(p)) != FBF_OK) {
        fbf__message(err, size, "a triangle has a vertex index out of range");
        return st;
    }
    if ((st = face_areas(p, &bad)) != FBF_OK) {
        fbf__message(err, size, "triangle %d: its area is %s", bad - 1,
                     st == FBF_E_NOT_FINITE ? "not finite (a position is NaN or infinite)"
                                            : "zero or not representable in double");
        return st;
    }
    if ((st = fbf_neighborhoods(p)) != FBF_OK) {
        if (st == FBF_E_BAD_MESH)
            fbf__message(err, size, "vertex %d is on no triangle", lonely_vertex(p) - 1);
        else
            fbf__message(err, size, "%s while listing the triangles of each vertex",
                         fbf_status_string(st));
        return st;
    }
    if ((st = fbf_vector_S(p)) != FBF_OK)
        fbf__message(err, size, "the vertex area vectors (Eq. 1) sum to a length that is zero or "
                     "not finite: Eq. 2 has no scale factor");
    return st;
}
