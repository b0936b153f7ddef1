/* fbf_paper: allocation of the paper's 1-based arrays (index 0 allocated, never used). */
#include "fiberfluid/paper.h"
#include "common.h"

#include <string.h>

static double *doubles(const fbf_allocator *a, int count, int *ok)
{
    double *p = fbf__calloc(a, (size_t)count + 1, sizeof *p);
    if (!p) *ok = 0;
    return p;
}

static int *ints(const fbf_allocator *a, int count, int *ok)
{
    int *p = fbf__calloc(a, (size_t)count + 1, sizeof *p);
    if (!p) *ok = 0;
    return p;
}

fbf_status fbf_paper_init(fbf_paper *p, int Dim, int NVertex, int NFaces,
                          const fbf_allocator *allocator)
{
    const fbf_allocator *a;
    int ok = 1, d;
    if (!p) return FBF_E_INVALID_ARGUMENT;
    memset(p, 0, sizeof *p);
    if ((Dim != 2 && Dim != 3) || NVertex < Dim + 1 || NFaces < Dim + 1 ||
        NVertex > (0x7fffffff - 1) / Dim - 1)
        return FBF_E_INVALID_ARGUMENT;
    p->allocator = fbf__allocator_or_default(allocator);
    a = &p->allocator;
    p->Dim = Dim;
    p->NVertex = NVertex;
    p->NFaces = NFaces;
    p->n = Dim * NVertex + 1;
    p->X = doubles(a, NVertex, &ok);
    p->Y = doubles(a, NVertex, &ok);
    p->Z = doubles(a, NVertex, &ok);
    for (d = 1; d <= Dim; d++) p->V[d] = ints(a, NFaces, &ok);
    p->PerpendicularFaceX = doubles(a, NFaces, &ok);
    p->PerpendicularFaceY = doubles(a, NFaces, &ok);
    p->PerpendicularFaceZ = doubles(a, NFaces, &ok);
    p->PerpendicularFace = doubles(a, NFaces, &ok);
    p->NFacesSharingVertex = ints(a, NVertex, &ok);
    p->Shared = fbf__calloc(a, (size_t)NVertex + 1, sizeof *p->Shared);
    if (!p->Shared) ok = 0;
    p->PerpendicularVertexX = doubles(a, NVertex, &ok);
    p->PerpendicularVertexY = doubles(a, NVertex, &ok);
    p->PerpendicularVertexZ = doubles(a, NVertex, &ok);
    p->PerpendicularVertex = doubles(a, NVertex, &ok);
    p->Fixed = ints(a, p->n, &ok);
    p->ForceX = doubles(a, NVertex, &ok);
    p->ForceY = doubles(a, NVertex, &ok);
    p->ForceZ = doubles(a, NVertex, &ok);
    p->B = doubles(a, p->n, &ok);
    p->indx = ints(a, p->n, &ok);
    if (!ok) {
        fbf_paper_free(p);
        return FBF_E_NOMEM;
    }
    p->Yx = p->Yy = p->Yz = 1.0;
    p->FixedDiagonal = FBF_PAPER_FIXED_DIAGONAL;
    if (Dim == 3) p->GravityZ = -1.0;
    else p->GravityY = -1.0;
    return FBF_OK;
}

void fbf_paper_free(fbf_paper *p)
{
    const fbf_allocator *a;
    int d;
    if (!p || !p->allocator.free) return; /* never initialised, or freed already */
    a = &p->allocator;
    fbf__free(a, p->X);
    fbf__free(a, p->Y);
    fbf__free(a, p->Z);
    for (d = 1; d <= 3; d++) fbf__free(a, p->V[d]);
    fbf__free(a, p->PerpendicularFaceX);
    fbf__free(a, p->PerpendicularFaceY);
    fbf__free(a, p->PerpendicularFaceZ);
    fbf__free(a, p->PerpendicularFace);
    fbf__free(a, p->NFacesSharingVertex);
    if (p->Shared) fbf__free(a, p->Shared[1]); /* one block holds every row: see neighborhoods */
    fbf__free(a, p->Shared);
    fbf__free(a, p->PerpendicularVertexX);
    fbf__free(a, p->PerpendicularVertexY);
    fbf__free(a, p->PerpendicularVertexZ);
    fbf__free(a, p->PerpendicularVertex);
    fbf__free(a, p->Fixed);
    fbf__free(a, p->Connections);
    fbf__free(a, p->ForceX);
    fbf__free(a, p->ForceY);
    fbf__free(a, p->ForceZ);
    fbf_matrix_free(p->A, a);
    fbf__free(a, p->B);
    fbf__free(a, p->indx);
    memset(p, 0, sizeof *p);
}

fbf_status fbf_paper_init_mesh(fbf_paper *p, int vertex_count, const double *positions,
                               int triangle_count, const int *triangles,
                               const fbf_allocator *allocator)
{
    fbf_status st;
    int i, k, c;
    if (!positions || !triangles) return FBF_E_INVALID_ARGUMENT;
    if ((st = fbf_paper_init(p, 3, vertex_count, triangle_count, allocator)) != FBF_OK) return st;
    for (i = 0; i < vertex_count; i++) {
        p->X[i + 1] = positions[3 * i];
        p->Y[i + 1] = positions[3 * i + 1];
        p->Z[i + 1] = positions[3 * i + 2];
    }
    for (k = 0; k < triangle_count; k++)
        for (c = 0; c < 3; c++) p->V[c + 1][k + 1] = triangles[3 * k + c] + 1;
    return FBF_OK;
}
