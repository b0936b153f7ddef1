/* The response columns of the factor in hand: pinned for their owners, else cached under a
 * memory cap (columns.h). */
#include "columns.h"

#include "common.h"

#include <string.h>

size_t fbf__columns_block_bytes(int N) { return 3 * ((size_t)3 * N + 2) * sizeof(double); }

static fbf_status allocate(fbf__columns *c, const fbf_allocator *a, int N)
{
    if (c->block) return FBF_OK;
    c->block = fbf__calloc(a, (size_t)N + 1, sizeof *c->block);
    c->stamp = fbf__calloc(a, (size_t)N + 1, sizeof *c->stamp);
    c->used = fbf__calloc(a, (size_t)N + 1, sizeof *c->used);
    c->pin = fbf__calloc(a, (size_t)N + 1, sizeof *c->pin);
    if (!c->block || !c->stamp || !c->used || !c->pin) {
        fbf__free(a, c->block), fbf__free(a, c->stamp), fbf__free(a, c->used);
        fbf__free(a, c->pin);
        c->block = NULL, c->stamp = NULL, c->used = NULL, c->pin = NULL;
        return FBF_E_NOMEM;
    }
    c->vertices = N;
    return FBF_OK;
}

size_t fbf__columns_unpinned_bytes(const fbf__columns *c) { return c->held - c->pinned; }

/* Frees the least recently used unpinned block other than v's; 0 when there is none. */
static int evict_one(fbf__columns *c, const fbf_allocator *a, int v, size_t bytes)
{
    int i, oldest = 0;
    for (i = 1; i <= c->vertices; i++)
        if (c->block[i] && !c->pin[i] && i != v && (!oldest || c->used[i] < c->used[oldest]))
            oldest = i;
    if (!oldest) return 0;
    fbf__free(a, c->block[oldest]);
    c->block[oldest] = NULL;
    c->held -= bytes;
    return 1;
}

/* Evicts down to the cap with room for `room` more unpinned bytes (v's block stays). */
static void trim(fbf__columns *c, const fbf_allocator *a, int v, size_t room, size_t bytes)
{
    while (fbf__columns_unpinned_bytes(c) + room > c->cap && evict_one(c, a, v, bytes)) continue;
}

/* v's pin bits become `bits`: its block's bytes move between the pinned and the LRU's. */
static void set_pin(fbf__columns *c, int v, unsigned bits, size_t bytes)
{
    if (c->block[v] && !c->pin[v] != !bits) {
        if (bits) c->pinned += bytes;
        else c->pinned -= bytes;
    }
    c->pin[v] = bits;
}

fbf_status fbf__columns_get(fbf__columns *c, fbf__system *s, const fbf_allocator *a, int v,
                            const double **out)
{
    const int N = s->p->NVertex;
    const size_t len = (size_t)s->p->n + 1, bytes = fbf__columns_block_bytes(N);
    double *col[3];
    fbf_status st;
    int d;
    if ((st = allocate(c, a, N)) != FBF_OK) return st;
    c->used[v] = ++c->clock;
    if (c->block[v] && c->stamp[v] == s->generation) {
        *out = c->block[v];
        return FBF_OK;
    }
    if (!c->block[v]) { /* a pinned one is beyond the cap: it evicts nothing */
        if (!c->pin[v]) trim(c, a, v, bytes, bytes);
        if (!(c->block[v] = fbf__calloc(a, 3 * len, sizeof(double)))) return FBF_E_NOMEM;
        c->held += bytes;
        if (c->pin[v]) c->pinned += bytes;
    }
    for (d = 0; d < 3; d++) col[d] = c->block[v] + d * len;
    c->stamp[v] = 0;
    if ((st = fbf__system_unit_responses(s, v, col)) != FBF_OK) return st;
    c->stamp[v] = s->generation;
    c->solves++;
    *out = c->block[v];
    return FBF_OK;
}

int fbf__columns_ready(const fbf__columns *c, const fbf__system *s, int v)
{
    return c->block && c->block[v] && c->stamp[v] == s->generation;
}

fbf_status fbf__columns_pin_set(fbf__columns *c, const fbf__system *s, const fbf_allocator *a,
                                unsigned owner, const int *v, int count)
{
    const int N = s->p->NVertex;
    const size_t bytes = fbf__columns_block_bytes(N);
    fbf_status st;
    int i;
    if ((st = allocate(c, a, N)) != FBF_OK) return st;
    /* nothing is evicted between the two loops, so a block the new set keeps stays held */
    for (i = 1; i <= c->vertices; i++)
        if (c->pin[i] & owner) set_pin(c, i, c->pin[i] & ~owner, bytes);
    for (i = 0; i < count; i++) set_pin(c, v[i], c->pin[v[i]] | owner, bytes);
    trim(c, a, 0, 0, bytes);
    return FBF_OK;
}

void fbf__columns_unpin_all(fbf__columns *c, unsigned owner)
{
    const size_t bytes = fbf__columns_block_bytes(c->vertices);
    int i;
    if (!c->pin) return;
    for (i = 1; i <= c->vertices; i++)
        if (c->pin[i] & owner) set_pin(c, i, c->pin[i] & ~owner, bytes);
}

int fbf__columns_pinned(const fbf__columns *c, unsigned owner, int v)
{
    return c->pin && (c->pin[v] & owner) != 0;
}

void fbf__columns_forget(fbf__columns *c)
{
    if (c->stamp) memset(c->stamp, 0, ((size_t)c->vertices + 1) * sizeof *c->stamp);
}

void fbf__columns_free(fbf__columns *c, const fbf_allocator *a)
{
    int i;
    if (c->block)
        for (i = 0; i <= c->vertices; i++) fbf__free(a, c->block[i]);
    fbf__free(a, c->block), fbf__free(a, c->stamp), fbf__free(a, c->used);
    fbf__free(a, c->pin);
    memset(c, 0, sizeof *c);
}
