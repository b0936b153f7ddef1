#include "helpers.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Each block carries its size in a header so that frees can be counted. */
typedef union header { size_t size; long double align; } header;

static void *counting_alloc(size_t size, void *user)
{
    test_alloc *s = user;
    header *h;
    s->calls++;
    if (s->fail_at > 0 && s->calls == s->fail_at) return NULL;
    h = malloc(sizeof *h + size);
    if (!h) return NULL;
    h->size = size;
    s->live++;
    s->live_bytes += size;
    if (s->live_bytes > s->peak_bytes) s->peak_bytes = s->live_bytes;
    return h + 1;
}

static void counting_free(void *ptr, void *user)
{
    test_alloc *s = user;
    header *h;
    if (!ptr) return;
    h = (header *)ptr - 1;
    s->live--;
    s->live_bytes -= h->size;
    free(h);
}

fbf_allocator test_allocator(test_alloc *state)
{
    fbf_allocator a;
    a.alloc = counting_alloc;
    a.free = counting_free;
    a.user = state;
    return a;
}

const char *test_mesh_path(const char *name, char *buf, size_t size)
{
    const char *dir = getenv("FBF_MESHES");
    snprintf(buf, size, "%s/%s", dir && *dir ? dir : "../shared/meshes", name);
    return buf;
}
