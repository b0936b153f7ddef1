/* The body as a mesh: its triangles, its fixed axes and its current shape as a new fbf_mesh
 * (fiberfluid.h, "Since 0.5.0"), so a host saves a deformed body without rebuilding one. */
#include "body.h"
#include "common.h"

#include <string.h>

int fbf_body_triangle_count(const fbf_body *b) { return b ? b->p.NFaces : 0; }

fbf_status fbf_body_get_triangles(const fbf_body *b, int *tri)
{
    int k, d;
    if (!b || !tri) return FBF_E_INVALID_ARGUMENT;
    for (k = 0; k < b->p.NFaces; k++) /* the paper's V[1..3][1..NFaces], 1-based vertices */
        for (d = 0; d < 3; d++) tri[3 * k + d] = b->p.V[d + 1][k + 1] - 1;
    return FBF_OK;
}

fbf_status fbf_body_get_fixed(const fbf_body *b, unsigned *axes)
{
    int i;
    if (!b || !axes) return FBF_E_INVALID_ARGUMENT;
    for (i = 0; i < b->N; i++) axes[i] = (unsigned)fbf_body_is_fixed(b, i);
    return FBF_OK;
}

fbf_status fbf_body_to_mesh(const fbf_body *b, const fbf_allocator *allocator, fbf_mesh *out)
{
    const fbf_allocator al = fbf__allocator_or_default(allocator);
    fbf_status st;
    if (out) memset(out, 0, sizeof *out);
    if (!b || !out) return FBF_E_INVALID_ARGUMENT;
    if ((st = fbf__mesh_alloc(&al, b->N, b->p.NFaces, out)) != FBF_OK) return st;
    (void)fbf_body_get_positions(b, out->positions);
    (void)fbf_body_get_triangles(b, out->triangles);
    return FBF_OK;
}
