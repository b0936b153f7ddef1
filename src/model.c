/* The shared, read-only part of a body (model.h). */
#include "model.h"

#include "common.h"

#include <string.h>

static void free_arrays(fbf__model *m)
{
    const fbf_allocator *a = &m->allocator;
    int d;
    for (d = 0; d < 3; d++) fbf__free(a, m->rest[d]);
    for (d = 0; d < 3; d++) fbf__free(a, m->rest_S[d]);
    fbf__free(a, m->triangles);
    fbf__free(a, m->face_neighbours);
    fbf__free(a, m->kept);
    fbf__free(a, m->elastic_K);
}

fbf_status fbf__model_new(const fbf_body_def *def, const fbf_allocator *a, fbf__model **out)
{
    const int N = def->vertex_count, F = def->triangle_count;
    fbf__model *m = fbf__calloc(a, 1, sizeof *m);
    int d, i, ok;
    *out = NULL;
    if (!m) return FBF_E_NOMEM;
    m->refs = 1;
    m->allocator = *a;
    m->def = *def;
    m->def.positions = NULL; /* the host's: gone after create */
    m->def.triangles = NULL;
    m->N = N;
    m->F = F;
    for (d = 0; d < 3; d++) m->rest[d] = fbf__calloc(a, (size_t)N + 1, sizeof(double));
    for (d = 0; d < 3; d++) m->rest_S[d] = fbf__calloc(a, (size_t)N + 1, sizeof(double));
    m->triangles = fbf__calloc(a, 3 * (size_t)F, sizeof(int));
    ok = m->rest[0] && m->rest[1] && m->rest[2] && m->triangles;
    for (d = 0; d < 3; d++) ok = ok && m->rest_S[d];
    if (!ok) {
        free_arrays(m);
        fbf__free(a, m);
        return FBF_E_NOMEM;
    }
    for (d = 0; d < 3; d++)
        for (i = 0; i < N; i++) m->rest[d][i + 1] = def->positions[3 * i + d];
    memcpy(m->triangles, def->triangles, 3 * (size_t)F * sizeof(int));
    *out = m;
    return FBF_OK;
}

fbf__model *fbf__model_share(fbf__model *m)
{
    fbf__refcount_add(&m->refs, 1);
    return m;
}

void fbf__model_release(fbf__model *m)
{
    fbf_allocator a;
    if (!m || fbf__refcount_add(&m->refs, -1) > 0) return;
    a = m->allocator;
    free_arrays(m);
    fbf__free(&a, m);
}
