/* The response columns of the factor in hand (src/columns.c): for vertex v, H e_{v,x},
 * H e_{v,y}, H e_{v,z}, the solutions of the paper's system A x = e for a unit load on each axis
 * of v (n + 1 doubles each, the pressure last; H = K^-1 - Z Z^T / S.Z with the volume row
 * held). Solved on first use for the factor's generation and kept, under a memory cap with
 * least-recently-used eviction: the tools' contact compliance (src/contact.c) and the drag
 * frames of linear mode (src/body_step.c) read them. */
#ifndef FBF_COLUMNS_H
#define FBF_COLUMNS_H

#include "solve.h"

#include <stddef.h>

typedef struct fbf__columns {
    double **block;   /* [1..N]: 3 (n + 1) doubles of vertex v, NULL when not held */
    int *stamp;       /* [1..N]: the generation of the factor they were solved with */
    long *used;       /* [1..N]: the clock when last read */
    long clock;
    int vertices;     /* N once allocated */
    size_t cap;       /* bytes the blocks may hold (at least one block is always allowed) */
    size_t held;      /* bytes they hold now */
    long solves;      /* vertices solved for, summed (for the tests and the bench) */
} fbf__columns;

/* *out = the columns of vertex v (1-based) for the factor of s, solved now when not held for
 * its generation; may evict the least recently used other vertex's to stay under the cap. The
 * pointer is valid until the next call. */
fbf_status fbf__columns_get(fbf__columns *c, fbf__system *s, const fbf_allocator *a, int v,
                            const double **out);
/* Whether v's columns are held for the factor of s (no solve needed). */
int fbf__columns_ready(const fbf__columns *c, const fbf__system *s, int v);
/* Bytes of one vertex's block for N vertices. */
size_t fbf__columns_block_bytes(int N);
/* Every block becomes stale (solved again on next use). */
void fbf__columns_forget(fbf__columns *c);
void fbf__columns_free(fbf__columns *c, const fbf_allocator *a);

#endif
