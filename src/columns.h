/* The response columns of the factor in hand (src/columns.c): for vertex v, H e_{v,x},
 * H e_{v,y}, H e_{v,z}, the solutions of the paper's system A x = e for a unit load on each axis
 * of v (n + 1 doubles each, the pressure last; H = K^-1 - Z Z^T / S.Z with the volume row
 * held). Solved on first use for the factor's generation and kept: the tools' contact
 * (src/contact.c) and the drag frames of linear mode (src/body_step.c) read them.
 *
 * Two kinds of block. A pinned block is kept for its owners (a bit each, FBF__PIN_*) whatever
 * its age: the contact pins the vertices of its rows, so a press whose rows outgrow the cap
 * solves each vertex once instead of evicting its own columns every solve (issue 22); a second
 * owner (src/haptic.c's candidates) pins its own set with its own bit. The other blocks are kept
 * under a memory cap (fbf_body_def.column_cache_bytes) with least-recently-used eviction; pinned
 * bytes are beyond the cap. A block no owner pins any more goes back to the LRU. */
#ifndef FBF_COLUMNS_H
#define FBF_COLUMNS_H

#include "solve.h"

#include <stddef.h>

/* The owners of pins: one bit each. */
#define FBF__PIN_CONTACT 1u
#define FBF__PIN_HAPTIC 2u

typedef struct fbf__columns {
    double **block;   /* [1..N]: 3 (n + 1) doubles of vertex v, NULL when not held */
    int *stamp;       /* [1..N]: the generation of the factor they were solved with */
    long *used;       /* [1..N]: the clock when last read */
    unsigned *pin;    /* [1..N]: the owners' bits that keep v's block (0: the LRU's) */
    long clock;
    int vertices;     /* N once allocated */
    size_t cap;       /* bytes the unpinned blocks may hold (at least one is always allowed) */
    size_t held;      /* bytes all blocks hold now */
    size_t pinned;    /* of those, the pinned blocks' */
    long solves;      /* vertices solved for, summed (for the tests and the bench) */
} fbf__columns;

/* *out = the columns of vertex v (1-based) for the factor of s, solved now when not held for
 * its generation; may evict the least recently used unpinned other vertex's to keep the
 * unpinned blocks under the cap (a pinned v evicts nothing). The pointer is valid until the
 * next call. */
fbf_status fbf__columns_get(fbf__columns *c, fbf__system *s, const fbf_allocator *a, int v,
                            const double **out);
/* Whether v's columns are held for the factor of s (no solve needed). */
int fbf__columns_ready(const fbf__columns *c, const fbf__system *s, int v);
/* Bytes of one vertex's block for N vertices. */
size_t fbf__columns_block_bytes(int N);

/* The owner's pins become exactly the vertices v[0..count-1] (1-based, repeats allowed; a
 * vertex whose block is not held yet is kept once solved). The blocks it stops pinning that no
 * other owner pins go back to the LRU, the least recently used evicted now down to the cap.
 * Allocates the tables on first use (FBF_E_NOMEM: the pins are unchanged). */
fbf_status fbf__columns_pin_set(fbf__columns *c, const fbf__system *s, const fbf_allocator *a,
                                unsigned owner, const int *v, int count);
/* The owner pins nothing any more; its blocks go back to the LRU without eviction (the next
 * block brought in evicts down to the cap): for a failed step, whose retry pins them again. */
void fbf__columns_unpin_all(fbf__columns *c, unsigned owner);
/* Whether v's block is pinned by the owner. */
int fbf__columns_pinned(const fbf__columns *c, unsigned owner, int v);
/* Bytes the unpinned blocks hold (at most the cap, or one block, after a get or a pin_set). */
size_t fbf__columns_unpinned_bytes(const fbf__columns *c);

/* Every block becomes stale (solved again on next use; pins stay). */
void fbf__columns_forget(fbf__columns *c);
void fbf__columns_free(fbf__columns *c, const fbf_allocator *a);

#endif
