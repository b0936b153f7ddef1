/* libFuzzer target: a body made from the bytes, then a sequence of API calls decoded from them.
 *
 * Two bodies are made of the same def: A, under test, with the counting allocator of
 * fuzz_common.h (which can be told to fail one allocation), and its twin B with malloc. Every call
 * goes to A; only the calls that succeed on A are repeated on B. The promises checked:
 *  - a failing call leaves A bit-identical (positions, displacements, vertex areas, rest
 *    positions, pressure and volume bits) and sets a non-empty fbf_body_last_error;
 *  - a successful call leaves A finite (positions, displacements, areas, pressure, volume) and
 *    fbf_body_last_error empty, and B, which never saw the failed calls, bit-identical to A: a
 *    failed call changed no hidden state either;
 *  - a call that meets the injected allocation failure fails with FBF_E_NOMEM (or succeeds);
 *  - a step with an axis that no vertex holds fails with FBF_E_SINGULAR, a reset gives the rest
 *    shape and P = 0, the read-outs agree (positions_f is the float of positions) and nothing
 *    leaks (every block of A's allocator is freed by fbf_body_destroy);
 *  - after a step, fbf_body_get_stats succeeds (and agrees with the sized calls); after a
 *    successful one it counts increments >= 1 and rejected >= 0, its volume_error is finite and
 *    agrees with the volume, and A's and B's stats agree; under FBF_VOLUME_EXACT the volume is
 *    the target (the last fbf_body_set_volume that succeeded, or the rest volume) to 1e-9, or to
 *    what the rounding of the coordinates allows; only fbf_body_step changes the stats;
 *  - fbf_body_rest_volume is the volume at create and never changes;
 *  - with rigid tools (add_tool, set_tool_pose, remove_tool, their read-outs): the comparisons
 *    above include the contact forces, the reactions and every live tool's contact; these are
 *    finite after every successful call (area, mean pressure >= 0, 0 <= active <= N,
 *    iterations >= 0, nothing without an active vertex); add_tool gives a fresh id >= 0, the
 *    same on B; a vertex the host fixes carries no contact force after a step; a reset clears
 *    the contact forces and reactions; the tools' forces balance the contact forces; a step with
 *    an axis no vertex holds must fail (SINGULAR) only while no tool is alive;
 *  - with the calls of 0.4.0 (refactor, the material setters, set_forces, clear_forces,
 *    fix_many, clone): fbf_body_is_fixed agrees with the fixes made, after every call; the
 *    setters and batches return the status their input asks for, and change nothing a snapshot
 *    sees; refactor of an unheld body is SINGULAR and keeps the state and the stats; the twin
 *    may get a batch as its single calls and must agree anyway; a clone of a body with tools is
 *    UNSUPPORTED, a copy equals its original at once and replaces it (A's and B's: the twin
 *    comparison goes on between the copies), and an original kept alive beside A's copy (the
 *    sibling) goes on agreeing with it, bit for bit while they share the factor; the step
 *    stats' krylov_iterations and column_solves only where CG and the columns may run.
 *
 * The decoding of the bytes (a reader past the end gives zeros) is described in README.md. */
#include "fuzz_common.h"
#include "fuzz_select.h"

#include <float.h>
#include <limits.h>
#include <stddef.h>
#include <stdint.h>

#define MAX_VERTICES 42
#define MAX_TRIANGLES (2 * MAX_VERTICES) /* closed, genus 0 or 1: F = 2 (N - 2 + 2 g) */
#define MAX_OPS 64
#define MAX_INCREMENTS 32 /* summed over the steps of one input (one run stays fast) */
#define MAX_TOOLS 4       /* alive at once; an add_tool beyond them is skipped */
#define MAX_TOOL_ADDS 16  /* add_tool calls made per input (failed ones too); more are skipped */
#define MAX_BATCH 6       /* entries of a set_forces or fix_many */

/* ---------------------------------------------------------------------------------------------
 * Reading the bytes.
 */
typedef struct reader {
    const uint8_t *data;
    size_t size, pos;
} reader;

static int at_end(const reader *r) { return r->pos >= r->size; }

static unsigned u8(reader *r) { return r->pos < r->size ? r->data[r->pos++] : 0u; }

static uint64_t bytes_le(reader *r, int n)
{
    uint64_t v = 0;
    int k;
    for (k = 0; k < n; k++) v |= (uint64_t)u8(r) << (8 * k);
    return v;
}

static double raw_double(reader *r)
{
    uint64_t bits = bytes_le(r, 8);
    double x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

static const double pow10_table[15] = {1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0,
                                       1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7};

static double special(unsigned k)
{
    switch (k & 15u) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return 1e300;
    case 4: return -1e300;
    case 5: return DBL_MAX;
    case 6: return -DBL_MAX;
    case 7: return DBL_MIN;
    case 8: return 4.9406564584124654e-324; /* the smallest subnormal */
    case 9: return -0.0;
    case 10: return 1e-300;
    case 11: return 1e150;
    case 12: return -1e150;
    case 13: return 1e20;
    case 14: return -1e20;
    default: return -NAN;
    }
}

/* Any double: tag t, then
 *   t>>5 in 0..2: (int8) next byte / 8 * 10^((t & 31) % 9 - 4)   (moderate, either sign)
 *   3: 0;  4: (t & 31) - 16;  5: special(t)  (NaN, inf, 1e300, subnormal, -0, ...)
 *   6: the next 8 bytes as an IEEE double (little endian);  7: (int16) next 2 bytes / 256 */
static double value(reader *r)
{
    const unsigned t = u8(r);
    switch (t >> 5) {
    case 0:
    case 1:
    case 2: return (double)(int8_t)u8(r) / 8.0 * pow10_table[3 + (t & 31u) % 9];
    case 3: return 0.0;
    case 4: return (double)(t & 31u) - 16.0;
    case 5: return special(t);
    case 6: return raw_double(r);
    default: return (double)(int16_t)bytes_le(r, 2) / 256.0;
    }
}

/* A positive constant mostly: t < 0xF0 gives (1 + (t & 15)) * 10^((t >> 4) - 7), 1e-7 .. 1.6e8;
 * t >= 0xF0 gives value() (anything). */
static double positive(reader *r)
{
    const unsigned t = u8(r);
    if (t >= 0xF0) return value(r);
    return (1.0 + (t & 15u)) * pow10_table[t >> 4];
}

static void vec3(reader *r, double v[3])
{
    int k;
    for (k = 0; k < 3; k++) v[k] = value(r);
}

/* A vertex: b < 0xF0 gives b % n, otherwise one out of range (or a raw int). */
static int vertex(reader *r, int n)
{
    const unsigned b = u8(r);
    if (b < 0xF0) return (int)(b % (unsigned)n);
    switch (b & 7u) {
    case 0: return -1;
    case 1: return n;
    case 2: return n + 1;
    case 3: return INT_MIN;
    case 4: return INT_MAX;
    case 5: return -n;
    case 6: return n - 1; /* in range: the last one */
    default: return (int)(int32_t)(uint32_t)bytes_le(r, 4);
    }
}

/* Axis bits: usually b & 7; b >= 0xF8 gives b itself (unknown bits). */
static unsigned axes(reader *r)
{
    const unsigned b = u8(r);
    return b >= 0xF8 ? b : (b & 7u);
}

/* ---------------------------------------------------------------------------------------------
 * The bodies and what is compared.
 */
typedef struct snapshot {
    double pos[3 * MAX_VERTICES], disp[3 * MAX_VERTICES], area[3 * MAX_VERTICES];
    double rest[3 * MAX_VERTICES];
    double contact[3 * MAX_VERTICES], reaction[3 * MAX_VERTICES]; /* contact forces, reactions */
    fbf_tool_contact tool[MAX_TOOLS]; /* of the live tools, in the order of live_tools[] */
    double pressure, volume;
    uint64_t hash; /* fbf_body_state_hash: positions, P and the applied loads */
} snapshot;

/* The tools alive on A (and B: the ids agree), in the order they were added. */
static int live_tools[MAX_TOOLS], live_count;

static void take(const fbf_body *b, int n, snapshot *s)
{
    memset(s, 0, sizeof *s);
    FUZZ_CHECK(fbf_body_get_positions(b, s->pos) == FBF_OK, "get_positions failed");
    FUZZ_CHECK(fbf_body_get_displacements(b, s->disp) == FBF_OK, "get_displacements failed");
    FUZZ_CHECK(fbf_body_get_vertex_areas(b, s->area) == FBF_OK, "get_vertex_areas failed");
    FUZZ_CHECK(fbf_body_get_rest_positions(b, s->rest) == FBF_OK, "get_rest_positions failed");
    FUZZ_CHECK(fbf_body_get_contact_forces(b, s->contact) == FBF_OK, "get_contact_forces failed");
    FUZZ_CHECK(fbf_body_get_reactions(b, s->reaction) == FBF_OK, "get_reactions failed");
    {
        int t;
        for (t = 0; t < live_count; t++)
            FUZZ_CHECK(fbf_body_get_tool_contact(b, live_tools[t], &s->tool[t]) == FBF_OK,
                       "get_tool_contact(%d) of a live tool failed", live_tools[t]);
    }
    s->pressure = fbf_body_pressure(b);
    s->volume = fbf_body_volume(b);
    s->hash = fbf_body_state_hash(b);
    (void)n;
}

/* FBF_FUZZ_SKIP_TOOL_ITERATIONS in the environment: the comparisons leave out a tool contact's
 * iterations, which an increment without candidates leaves at the count of an earlier solve,
 * of a failed step too (corpus/api/crash-tool-iterations-after-failed-step.bin): to fuzz past
 * that known fault until it is fixed. */
static int skip_iterations(void)
{
    static int s = -1;
    if (s < 0) s = getenv("FBF_FUZZ_SKIP_TOOL_ITERATIONS") != NULL;
    return s;
}

/* Where two snapshots differ first ("" when they do not). */
static const char *difference(const snapshot *a, const snapshot *b, int n, char *buf, size_t size)
{
    /* reactions to 1e-12 of the largest: linear mode computes them from K u when read, and a
     * failed step's rollback may leave their last bits (cancellation near 0) unlike the twin's */
    const size_t m = 3 * (size_t)n;
    double reaction_scale = 0.0;
    size_t i;
    for (i = 0; i < m; i++) reaction_scale = fmax(reaction_scale, fabs(a->reaction[i]));
    for (i = 0; i < m; i++) {
        if (!fuzz_same_bits(&a->pos[i], &b->pos[i], sizeof(double))) {
            snprintf(buf, size, "position %lu: %.17g vs %.17g", (unsigned long)i, a->pos[i],
                     b->pos[i]);
            return buf;
        }
        if (!fuzz_same_bits(&a->disp[i], &b->disp[i], sizeof(double))) {
            snprintf(buf, size, "displacement %lu: %.17g vs %.17g", (unsigned long)i, a->disp[i],
                     b->disp[i]);
            return buf;
        }
        if (!fuzz_same_bits(&a->area[i], &b->area[i], sizeof(double))) {
            snprintf(buf, size, "vertex area %lu: %.17g vs %.17g", (unsigned long)i, a->area[i],
                     b->area[i]);
            return buf;
        }
        if (!fuzz_same_bits(&a->rest[i], &b->rest[i], sizeof(double))) {
            snprintf(buf, size, "rest position %lu: %.17g vs %.17g", (unsigned long)i,
                     a->rest[i], b->rest[i]);
            return buf;
        }
        if (!fuzz_same_bits(&a->contact[i], &b->contact[i], sizeof(double))) {
            snprintf(buf, size, "contact force %lu: %.17g vs %.17g", (unsigned long)i,
                     a->contact[i], b->contact[i]);
            return buf;
        }
        if (!(fabs(a->reaction[i] - b->reaction[i]) <= 1e-12 * reaction_scale) &&
            !fuzz_same_bits(&a->reaction[i], &b->reaction[i], sizeof(double))) {
            snprintf(buf, size, "reaction %lu: %.17g vs %.17g", (unsigned long)i, a->reaction[i],
                     b->reaction[i]);
            return buf;
        }
    }
    for (i = 0; i < (size_t)live_count; i++)
        if (!fuzz_same_bits(&a->tool[i], &b->tool[i], offsetof(fbf_tool_contact, iterations)) ||
            (a->tool[i].iterations != b->tool[i].iterations && !skip_iterations())) {
            snprintf(buf, size, "tool %d's contact: force (%.17g %.17g %.17g) area %.17g, %d "
                     "active, %d iterations vs (%.17g %.17g %.17g) %.17g, %d, %d", live_tools[i],
                     a->tool[i].force[0], a->tool[i].force[1], a->tool[i].force[2],
                     a->tool[i].area, a->tool[i].active_vertices, a->tool[i].iterations,
                     b->tool[i].force[0], b->tool[i].force[1], b->tool[i].force[2],
                     b->tool[i].area, b->tool[i].active_vertices, b->tool[i].iterations);
            return buf;
        }
    if (!fuzz_same_bits(&a->pressure, &b->pressure, sizeof(double))) {
        snprintf(buf, size, "pressure: %.17g vs %.17g", a->pressure, b->pressure);
        return buf;
    }
    if (!fuzz_same_bits(&a->volume, &b->volume, sizeof(double))) {
        snprintf(buf, size, "volume: %.17g vs %.17g", a->volume, b->volume);
        return buf;
    }
    if (a->hash != b->hash) {
        snprintf(buf, size, "state hash (applied loads): %016llx vs %016llx",
                 (unsigned long long)a->hash, (unsigned long long)b->hash);
        return buf;
    }
    return "";
}

/* Where B's positions differ from A's by more than 1e-6 of A's largest coordinate ("" when they
 * do not): the twin comparison once SPARSE_LU's kept pivots may differ (see run()). */
static const char *difference_beyond_rounding(const snapshot *a, const snapshot *b, int n,
                                              char *buf, size_t size)
{
    const size_t m = 3 * (size_t)n;
    double scale = 0.0;
    size_t i;
    for (i = 0; i < m; i++)
        if (fabs(a->pos[i]) > scale) scale = fabs(a->pos[i]);
    for (i = 0; i < m; i++)
        if (!(fabs(a->pos[i] - b->pos[i]) <= 1e-6 * scale)) {
            snprintf(buf, size, "position %lu: %.17g vs %.17g (beyond 1e-6 of %g)",
                     (unsigned long)i, a->pos[i], b->pos[i], scale);
            return buf;
        }
    return "";
}

static void check_finite(const snapshot *s, int n, const char *after)
{
    const size_t m = 3 * (size_t)n;
    long k;
    k = fuzz_first_non_finite(s->pos, m);
    FUZZ_CHECK(k < 0, "after %s: position %ld = %g", after, k, s->pos[k]);
    k = fuzz_first_non_finite(s->disp, m);
    FUZZ_CHECK(k < 0, "after %s: displacement %ld = %g", after, k, s->disp[k]);
    k = fuzz_first_non_finite(s->area, m);
    FUZZ_CHECK(k < 0, "after %s: vertex area %ld = %g", after, k, s->area[k]);
    FUZZ_CHECK(isfinite(s->pressure), "after %s: P = %g", after, s->pressure);
    FUZZ_CHECK(isfinite(s->volume), "after %s: volume = %g", after, s->volume);
    k = fuzz_first_non_finite(s->contact, m);
    FUZZ_CHECK(k < 0, "after %s: contact force %ld = %g", after, k, s->contact[k]);
    k = fuzz_first_non_finite(s->reaction, m);
    FUZZ_CHECK(k < 0, "after %s: reaction %ld = %g", after, k, s->reaction[k]);
    for (k = 0; k < live_count; k++) {
        const fbf_tool_contact *t = &s->tool[k];
        FUZZ_CHECK(isfinite(t->force[0]) && isfinite(t->force[1]) && isfinite(t->force[2]) &&
                       isfinite(t->area) && t->area >= 0.0 && isfinite(t->mean_pressure) &&
                       t->mean_pressure >= 0.0 && t->active_vertices >= 0 &&
                       t->active_vertices <= n && t->iterations >= 0,
                   "after %s: tool %d's contact: force (%g %g %g), area %g, mean pressure %g, "
                   "%d active vertices, %d iterations", after, live_tools[k], t->force[0],
                   t->force[1], t->force[2], t->area, t->mean_pressure, t->active_vertices,
                   t->iterations);
        if (t->active_vertices == 0)
            FUZZ_CHECK(t->area == 0.0 && t->force[0] == 0.0 && t->force[1] == 0.0 &&
                           t->force[2] == 0.0 && t->mean_pressure == 0.0,
                       "after %s: tool %d has no active vertex but force (%g %g %g), area %g",
                       after, live_tools[k], t->force[0], t->force[1], t->force[2], t->area);
    }
}

/* One call of the sequence. */
typedef enum call_kind {
    CALL_FIX,
    CALL_ACCELERATION,
    CALL_FORCE,
    CALL_DISPLACEMENT,
    CALL_STEP,
    CALL_RESET,
    CALL_NULL_ACCELERATION,
    CALL_NULL_FORCE,
    CALL_NULL_DISPLACEMENT,
    CALL_VOLUME,
    CALL_ADD_TOOL,
    CALL_TOOL_POSE,
    CALL_REMOVE_TOOL,
    CALL_REFACTOR, /* 0.4.0 from here */
    CALL_YOUNG,
    CALL_SURFACE_TENSION,
    CALL_DENSITY,
    CALL_FORCES,
    CALL_CLEAR_FORCES,
    CALL_FIX_MANY,
    CALL_CLONE
} call_kind;

static const char *const call_names[] = {"fix", "set_acceleration", "set_force",
                                         "set_displacement", "step", "reset",
                                         "set_acceleration(NULL)", "set_force(NULL)",
                                         "set_displacement(NULL)", "set_volume", "add_tool",
                                         "set_tool_pose", "remove_tool", "refactor", "set_young",
                                         "set_surface_tension", "set_density", "set_forces",
                                         "clear_forces", "fix_many", "clone"};

typedef struct call {
    call_kind kind;
    int vertex;
    unsigned axes;
    double v[3];
    int increments;
    fbf_tool_def tool; /* add_tool; its position and rotation also set_tool_pose's */
    double points[3 * 12]; /* a hull's */
    int tool_id;       /* set_tool_pose, remove_tool */
    unsigned nulls;    /* add_tool: 1 def, 2 id NULL; set_tool_pose: 1 position, 2 rotation;
                          set_young: 1 young; set_forces, fix_many: 1 vertices, 2 forces;
                          clone: 1 copy NULL */
    int count;                        /* set_forces, fix_many: the entries */
    int vertices[MAX_BATCH];          /* their vertices (c->axes: fix_many's axes) */
    double forces[3 * MAX_BATCH];     /* set_forces' forces */
    int singles;       /* set_forces, fix_many, clear_forces: the twin gets the single calls */
    int keep;          /* clone: the original of A stays, as A's sibling (see world) */
} call;

static int added_id; /* the id the last add_tool of apply() gave */
static fbf_body *cloned; /* the copy the last clone of apply() made (NULL if it failed) */

static fbf_status apply(fbf_body *b, const call *c)
{
    switch (c->kind) {
    case CALL_FIX: return fbf_body_fix(b, c->vertex, c->axes);
    case CALL_ACCELERATION: return fbf_body_set_acceleration(b, c->v);
    case CALL_FORCE: return fbf_body_set_force(b, c->vertex, c->v);
    case CALL_DISPLACEMENT: return fbf_body_set_displacement(b, c->vertex, c->v);
    case CALL_STEP: return fbf_body_step(b, c->increments);
    case CALL_RESET: return fbf_body_reset(b);
    case CALL_NULL_ACCELERATION: return fbf_body_set_acceleration(b, NULL);
    case CALL_NULL_FORCE: return fbf_body_set_force(b, c->vertex, NULL);
    case CALL_NULL_DISPLACEMENT: return fbf_body_set_displacement(b, c->vertex, NULL);
    case CALL_VOLUME: return fbf_body_set_volume(b, c->v[0]);
    case CALL_ADD_TOOL:
        added_id = -12345;
        return fbf_body_add_tool(b, c->nulls & 1u ? NULL : &c->tool,
                                 c->nulls & 2u ? NULL : &added_id);
    case CALL_TOOL_POSE:
        return fbf_body_set_tool_pose(b, c->tool_id, c->nulls & 1u ? NULL : c->tool.position,
                                      c->nulls & 2u ? NULL : c->tool.rotation);
    case CALL_REMOVE_TOOL: return fbf_body_remove_tool(b, c->tool_id);
    case CALL_REFACTOR: return fbf_body_refactor(b);
    case CALL_YOUNG: return fbf_body_set_young(b, c->nulls & 1u ? NULL : c->v);
    case CALL_SURFACE_TENSION: return fbf_body_set_surface_tension(b, c->v[0]);
    case CALL_DENSITY: return fbf_body_set_density(b, c->v[0]);
    case CALL_FORCES:
        return fbf_body_set_forces(b, c->count, c->nulls & 1u ? NULL : c->vertices,
                                   c->nulls & 2u ? NULL : c->forces);
    case CALL_CLEAR_FORCES: return fbf_body_clear_forces(b);
    case CALL_FIX_MANY:
        return fbf_body_fix_many(b, c->count, c->nulls & 1u ? NULL : c->vertices, c->axes);
    case CALL_CLONE:
        cloned = (fbf_body *)(void *)&cloned; /* not NULL: a failed clone must set it to NULL */
        return fbf_body_clone(b, c->nulls & 1u ? NULL : &cloned);
    }
    return FBF_E_INVALID_ARGUMENT;
}

/* The twin's version of a batch (c->singles): the single calls it stands for, in order
 * (fiberfluid.h: set_forces is set_force per entry, fix_many fix per entry, clear_forces a zero
 * force on every vertex); any other call as apply(). */
static fbf_status apply_singles(fbf_body *b, const call *c, int n)
{
    static const double zero[3] = {0.0, 0.0, 0.0};
    fbf_status st = FBF_OK;
    int k;
    if (!c->singles) return apply(b, c);
    switch (c->kind) {
    case CALL_FORCES:
        for (k = 0; k < c->count && st == FBF_OK; k++)
            st = fbf_body_set_force(b, c->vertices[k], c->forces + 3 * k);
        return st;
    case CALL_FIX_MANY:
        for (k = 0; k < c->count && st == FBF_OK; k++)
            st = fbf_body_fix(b, c->vertices[k], c->axes);
        return st;
    case CALL_CLEAR_FORCES:
        for (k = 0; k < n && st == FBF_OK; k++) st = fbf_body_set_force(b, k, zero);
        return st;
    default: return apply(b, c);
    }
}

/* A's progress callback: counts its calls, checks its arguments, and returns nonzero at call
 * number cancel_at (0: never), once. */
typedef struct progress_state {
    long calls, cancel_at;
    int hit;
    int last_done, total; /* of the step under way: total = its increments */
    int adaptive;         /* tolerance > 0: total is the step's estimate, not its increments */
} progress_state;

static int progress(int done, int total, void *user)
{
    progress_state *p = user;
    if (!p->adaptive)
        FUZZ_CHECK(total == p->total, "progress(%d, %d) during a step of %d increments", done,
                   total, p->total);
    FUZZ_CHECK(done == p->last_done + 1 && done <= total, "progress(%d, %d) after progress(%d)",
               done, total, p->last_done);
    p->last_done = done;
    if (++p->calls == p->cancel_at) {
        p->hit = 1;
        return 1;
    }
    return 0;
}

/* The harness's own support functions (FBF_TOOL_SUPPORT): a sphere of radius r or a box of
 * half extents h, in the tool frame; nan: 0 never NaN, 1 NaN along directions with z < -0.5,
 * 2 always NaN (the header asks for finite points: the library must refuse the step, cleanly). */
typedef struct support_shape {
    int box, nan;
    double r, h[3];
} support_shape;

static void support_of(const double dir[3], double out[3], void *user)
{
    const support_shape *s = user;
    const double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    int k;
    if (s->nan == 2 || (s->nan == 1 && len > 0.0 && dir[2] < -0.5 * len)) {
        out[0] = out[1] = out[2] = NAN;
        return;
    }
    for (k = 0; k < 3; k++)
        if (s->box) out[k] = dir[k] < 0.0 ? -s->h[k] : s->h[k];
        else out[k] = len > 0.0 ? s->r * dir[k] / len : 0.0;
}

typedef struct world {
    fbf_body *a, *b; /* under test, and its twin */
    double size, centre[3]; /* the mesh's size (positive() at make_mesh) and its box's centre */
    support_shape supports[MAX_TOOL_ADDS]; /* the SUPPORT tools' users (outlive the bodies' use) */
    int tool_adds;                /* add_tool calls made (of MAX_TOOL_ADDS) */
    int tool_slots;               /* 1 + the largest id add_tool gave */
    int removed_id;               /* the last tool removed (-2: none) */
    int forces_stale;             /* remove_tool or reset since the last successful step: the
                                     tools' forces and the contact forces need not balance */
    fuzz_alloc *alloc;
    const fbf_allocator *al;  /* A's allocator (alloc's) */
    progress_state *progress; /* A's callback (never called if struct_size leaves it out) */
    int max_increments;       /* the def's, or the default if struct_size leaves it out */
    int n;
    unsigned fixed[MAX_VERTICES]; /* the axes fixed on A (successful fix calls) */
    int calls;
    int increments_left;          /* of MAX_INCREMENTS; a step asking for more is skipped */
    int sparse_lu;                /* the def asked for FBF_SOLVER_SPARSE_LU */
    int volume_exact;             /* the def's volume (or the default) is FBF_VOLUME_EXACT */
    int adaptive;                 /* the def's tolerance (or the default) is > 0 */
    int linear;                   /* the def's mode is FBF_MODE_LINEAR */
    double rest_volume;           /* fbf_body_rest_volume at create */
    double target_volume;         /* the rest volume, or the last set_volume that succeeded */
    double applied_volume;        /* the volume the last successful step reached for (to
                                     rounding), or the rest volume after create and reset */
    fbf_step_stats stats;         /* A's stats after its last step (only a step changes them) */
    /* Since 0.4.0. */
    int calls_0_4;                /* the def asked for the 0.4.0 fields: calls are read % 25 */
    int calls_0_8;                /* and mode bit 4: % 28, with select, normals, from_float */
    fbf_body_def def;             /* A's def (its positions and triangles not kept: A's rest
                                     positions and triangles stand for them) */
    uint64_t hash0;               /* A's state hash at create */
    double young[3], gamma, density; /* the material in use: the def's, or the last setter's */
    int refactor_iterations;      /* the def's (or the default) */
    size_t column_cache_bytes;    /* the def's (or the default) */
    int whole_system;             /* the solver is DENSE_LU or SPARSE_LU (they never use CG) */
    int block;                    /* the solver is BLOCK (asked, or AUTO without fibers left out):
                                     its copies share the factor and step bit for bit */
    /* A clone whose byte asked for it keeps the original of A alive as A's sibling: it gets the
     * calls B gets and shares A's factor (BLOCK), so that a copy that writes the factor they
     * share shows as a difference from B, whose original is gone; without BLOCK the sibling
     * factors on its own and agrees with A to rounding only. */
    fbf_body *sibling;
    int sibling_exact;            /* the sibling is compared bit for bit */
    int eliminate;                /* the def's bc (or the default) is FBF_BC_ELIMINATE */
    /* set_displacement succeeded on the vertex since the last successful step (or reset): its
     * fixed axes may move in the next step */
    unsigned char support_moves[MAX_VERTICES];
} world;

/* fbf_body_is_fixed of every vertex of body is what the harness recorded (w->fixed), and 0 out
 * of range and for NULL. */
static void check_fixed(const world *w, const fbf_body *body, const char *who)
{
    const int bad[5] = {-1, w->n, w->n + 1, INT_MIN, INT_MAX};
    int i;
    for (i = 0; i < w->n; i++)
        FUZZ_CHECK(fbf_body_is_fixed(body, i) == (int)w->fixed[i], "%s: is_fixed(%d) = %d, "
                   "the calls fixed %u", who, i, fbf_body_is_fixed(body, i), w->fixed[i]);
    for (i = 0; i < 5; i++)
        FUZZ_CHECK(fbf_body_is_fixed(body, bad[i]) == 0, "%s: is_fixed(%d) = %d", who, bad[i],
                   fbf_body_is_fixed(body, bad[i]));
    FUZZ_CHECK(fbf_body_is_fixed(NULL, 0) == 0, "is_fixed(NULL, 0) = %d",
               fbf_body_is_fixed(NULL, 0));
}

/* The status a setter or batch of 0.4.0 must return (its input is checked whole first), or -1
 * when more than one is right (set_young with a NaN and a negative modulus: NOT_FINITE or
 * INVALID_ARGUMENT). *entry: the first bad entry of a batch (-1: none, or the count or arrays). */
static int expected_status(const world *w, const call *c, int *entry)
{
    int k, non_finite = 0, not_positive = 0;
    *entry = -1;
    switch (c->kind) {
    case CALL_YOUNG:
        if (c->nulls & 1u) return FBF_E_INVALID_ARGUMENT;
        for (k = 0; k < 3; k++) {
            non_finite |= !isfinite(c->v[k]);
            not_positive |= isfinite(c->v[k]) && !(c->v[k] > 0.0);
        }
        if (non_finite && not_positive) return -1;
        return non_finite ? FBF_E_NOT_FINITE : not_positive ? FBF_E_INVALID_ARGUMENT : FBF_OK;
    case CALL_SURFACE_TENSION:
    case CALL_DENSITY:
        if (!isfinite(c->v[0])) return FBF_E_NOT_FINITE;
        return c->v[0] >= 0.0 ? FBF_OK : FBF_E_INVALID_ARGUMENT;
    case CALL_FORCES:
    case CALL_FIX_MANY:
        if (c->count < 0 || (c->count > 0 && (c->nulls & 1u)) ||
            (c->count > 0 && c->kind == CALL_FORCES && (c->nulls & 2u)))
            return FBF_E_INVALID_ARGUMENT;
        for (k = 0; k < c->count; k++) {
            *entry = k;
            if (c->vertices[k] < 0 || c->vertices[k] >= w->n) return FBF_E_INVALID_ARGUMENT;
            if (c->kind == CALL_FORCES && (!isfinite(c->forces[3 * k]) ||
                                           !isfinite(c->forces[3 * k + 1]) ||
                                           !isfinite(c->forces[3 * k + 2])))
                return FBF_E_NOT_FINITE;
        }
        *entry = -1;
        if (c->kind == CALL_FIX_MANY && (c->axes & ~FBF_AXIS_ALL)) return FBF_E_INVALID_ARGUMENT;
        return FBF_OK;
    case CALL_CLEAR_FORCES: return FBF_OK;
    default: return -1;
    }
}

/* The calls that change nothing a snapshot sees when they succeed (the material and the loads'
 * targets act at the next step; a refactor keeps the state; a clone leaves its original). */
static int changes_nothing(call_kind kind)
{
    return kind == CALL_REFACTOR || kind == CALL_YOUNG || kind == CALL_SURFACE_TENSION ||
           kind == CALL_DENSITY || kind == CALL_FORCES || kind == CALL_CLEAR_FORCES ||
           kind == CALL_CLONE;
}

static int axis_unheld(const world *w)
{
    int d, i;
    for (d = 0; d < 3; d++) {
        for (i = 0; i < w->n && !(w->fixed[i] & (1u << d)); i++) continue;
        if (i == w->n) return 1;
    }
    return 0;
}

static const char *const shape_names[] = {"PLANE", "BOX", "SPHERE", "CAPSULE", "CYLINDER",
                                          "HULL", "SUPPORT"};

static void trace_tool(const call *c)
{
    const fbf_tool_def *t = &c->tool;
    int k;
    if (c->nulls & 1u) {
        fprintf(stderr, "(NULL def)");
        return;
    }
    if ((unsigned)t->shape <= FBF_TOOL_SUPPORT) fprintf(stderr, "(%s", shape_names[t->shape]);
    else fprintf(stderr, "(shape %d", (int)t->shape);
    switch (t->shape) {
    case FBF_TOOL_BOX:
        fprintf(stderr, " half_extents %.17g %.17g %.17g", t->half_extents[0], t->half_extents[1],
                t->half_extents[2]);
        break;
    case FBF_TOOL_SPHERE: fprintf(stderr, " radius %.17g", t->radius); break;
    case FBF_TOOL_CAPSULE:
    case FBF_TOOL_CYLINDER:
        fprintf(stderr, " radius %.17g half_length %.17g", t->radius, t->half_length);
        break;
    case FBF_TOOL_HULL:
        fprintf(stderr, " %d points", t->point_count);
        for (k = 0; k < t->point_count; k++)
            fprintf(stderr, " (%.17g %.17g %.17g)", t->points[3 * k], t->points[3 * k + 1],
                    t->points[3 * k + 2]);
        break;
    case FBF_TOOL_SUPPORT:
        if (!t->support) {
            fprintf(stderr, " support NULL");
        } else {
            const support_shape *sp = t->support_user;
            if (sp->box) fprintf(stderr, " support box %.17g %.17g %.17g", sp->h[0], sp->h[1],
                                 sp->h[2]);
            else fprintf(stderr, " support sphere %.17g", sp->r);
            fprintf(stderr, " nan %d", sp->nan);
        }
        fprintf(stderr, " centre %.17g %.17g %.17g", t->center[0], t->center[1], t->center[2]);
        break;
    default: break;
    }
    fprintf(stderr, ", position %.17g %.17g %.17g, rotation %.17g %.17g %.17g %.17g, friction %d,"
            " struct_size %lu%s)", t->position[0], t->position[1], t->position[2],
            t->rotation[0], t->rotation[1], t->rotation[2], t->rotation[3], (int)t->friction,
            (unsigned long)t->struct_size, c->nulls & 2u ? ", id NULL" : "");
}

/* FBF_FUZZ_TRACE set in the environment: print every call (to read a crash's input). */
static int tracing(void)
{
    static int t = -1;
    if (t < 0) t = getenv("FBF_FUZZ_TRACE") != NULL;
    return t;
}

/* The call, printed before it runs (a crash inside it shows what it was), then its status. */
static void trace_call(const world *w, const call *c)
{
    fprintf(stderr, "  %2d %s", w->calls, call_names[c->kind]);
    switch (c->kind) {
    case CALL_FIX: fprintf(stderr, "(%d, %u)", c->vertex, c->axes); break;
    case CALL_ACCELERATION: fprintf(stderr, "(%g, %g, %g)", c->v[0], c->v[1], c->v[2]); break;
    case CALL_FORCE:
    case CALL_DISPLACEMENT:
        fprintf(stderr, "(%d, %g, %g, %g)", c->vertex, c->v[0], c->v[1], c->v[2]);
        break;
    case CALL_STEP: fprintf(stderr, "(%d)", c->increments); break;
    case CALL_VOLUME: fprintf(stderr, "(%.17g)", c->v[0]); break;
    case CALL_ADD_TOOL: trace_tool(c); break;
    case CALL_TOOL_POSE:
        fprintf(stderr, "(%d, ", c->tool_id);
        if (c->nulls & 1u) fprintf(stderr, "NULL, ");
        else fprintf(stderr, "(%.17g, %.17g, %.17g), ", c->tool.position[0], c->tool.position[1],
                     c->tool.position[2]);
        if (c->nulls & 2u) fprintf(stderr, "NULL)");
        else fprintf(stderr, "(%.17g, %.17g, %.17g, %.17g))", c->tool.rotation[0],
                     c->tool.rotation[1], c->tool.rotation[2], c->tool.rotation[3]);
        break;
    case CALL_REMOVE_TOOL: fprintf(stderr, "(%d)", c->tool_id); break;
    case CALL_YOUNG:
        if (c->nulls & 1u) fprintf(stderr, "(NULL)");
        else fprintf(stderr, "(%.17g, %.17g, %.17g)", c->v[0], c->v[1], c->v[2]);
        break;
    case CALL_SURFACE_TENSION:
    case CALL_DENSITY: fprintf(stderr, "(%.17g)", c->v[0]); break;
    case CALL_FORCES:
    case CALL_FIX_MANY: {
        int k;
        fprintf(stderr, "(%d, ", c->count);
        if (c->nulls & 1u || c->count <= 0) fprintf(stderr, c->nulls & 1u ? "NULL" : "{}");
        for (k = 0; !(c->nulls & 1u) && k < c->count; k++) {
            fprintf(stderr, "%s%d", k ? " " : "{", c->vertices[k]);
            if (c->kind == CALL_FORCES)
                fprintf(stderr, ": %g %g %g", c->forces[3 * k], c->forces[3 * k + 1],
                        c->forces[3 * k + 2]);
            if (k + 1 == c->count) fprintf(stderr, "}");
        }
        if (c->kind == CALL_FORCES) fprintf(stderr, "%s)", c->nulls & 2u ? ", NULL forces" : "");
        else fprintf(stderr, ", %u)", c->axes);
        if (c->singles) fprintf(stderr, " [twin: single calls]");
        break;
    }
    case CALL_CLEAR_FORCES:
        if (c->singles) fprintf(stderr, " [twin: single calls]");
        break;
    case CALL_CLONE: fprintf(stderr, "(%s)", c->nulls & 1u ? "NULL" : c->keep ? "keep" : "");
        break;
    case CALL_NULL_FORCE:
    case CALL_NULL_DISPLACEMENT: fprintf(stderr, " vertex %d", c->vertex); break;
    default: break;
    }
}

static void trace_status(const world *w, fbf_status st)
{
    fprintf(stderr, " -> %s%s%s\n", fbf_status_string(st), st ? ": " : "",
            st ? fbf_body_last_error(w->a) : "");
}

/* fbf_body_get_stats of b, checked against the sized calls (a larger size zeroes the tail, a
 * smaller one writes no more than it, 0 and NULL are refused). */
static void stats_of(const fbf_body *b, fbf_step_stats *out)
{
    static unsigned char big[sizeof(fbf_step_stats) + 16], small[sizeof(fbf_step_stats)];
    size_t k;
    FUZZ_CHECK(fbf_body_get_stats(b, out) == FBF_OK, "get_stats failed");
    memset(big, 0xA5, sizeof big);
    FUZZ_CHECK(fbf_body_get_stats_sized(b, (fbf_step_stats *)(void *)big, sizeof big) == FBF_OK,
               "get_stats_sized(%lu) failed", (unsigned long)sizeof big);
    FUZZ_CHECK(memcmp(big, out, sizeof *out) == 0, "get_stats_sized(larger) differs");
    FUZZ_CHECK(fuzz_all_zero(big + sizeof *out, sizeof big - sizeof *out),
               "get_stats_sized(larger) left the tail non-zero");
    memset(small, 0xA5, sizeof small);
    FUZZ_CHECK(fbf_body_get_stats_sized(b, (fbf_step_stats *)(void *)small, sizeof(int)) ==
                   FBF_OK, "get_stats_sized(sizeof(int)) failed");
    FUZZ_CHECK(memcmp(small, out, sizeof(int)) == 0, "get_stats_sized(sizeof(int)) differs");
    for (k = sizeof(int); k < sizeof small; k++)
        FUZZ_CHECK(small[k] == 0xA5, "get_stats_sized(sizeof(int)) wrote byte %lu",
                   (unsigned long)k);
    FUZZ_CHECK(fbf_body_get_stats_sized(b, (fbf_step_stats *)(void *)small, 0) != FBF_OK,
               "get_stats_sized(0) succeeded");
    FUZZ_CHECK(fbf_body_get_stats_sized(b, NULL, sizeof *out) != FBF_OK,
               "get_stats_sized(NULL) succeeded");
    FUZZ_CHECK(fbf_body_get_stats(NULL, out) != FBF_OK, "get_stats(NULL body) succeeded");
    FUZZ_CHECK(fbf_body_get_stats(b, out) == FBF_OK, "get_stats failed");
}

/* The stats of A and B. max_error to 1e-12 (an estimate, |corrector - predictor| / extent): after
 * a failed step of A the contact solves of B reuse what they kept (W's columns, the active
 * block's factor) where A's compute them again, and the predictor may differ in its last bits
 * while the result agrees bit for bit (checked by the snapshots). */
static int same_stats(const fbf_step_stats *a, const fbf_step_stats *b)
{
    return a->increments == b->increments && a->rejected == b->rejected &&
           a->volume_iterations == b->volume_iterations &&
           a->refactorizations == b->refactorizations &&
           fabs(a->max_error - b->max_error) <= 1e-12 &&
           fuzz_same_bits(&a->volume_error, &b->volume_error, sizeof a->volume_error) &&
           a->krylov_iterations == b->krylov_iterations && a->column_solves == b->column_solves;
}

static void trace_stats(const char *who, const fbf_step_stats *s)
{
    fprintf(stderr, "     %s stats: %d increments, %d rejected, %d volume iterations, %d "
            "refactorizations, max_error %g, volume_error %g, %d krylov iterations, %d column "
            "solves\n", who, s->increments, s->rejected, s->volume_iterations,
            s->refactorizations, s->max_error, s->volume_error, s->krylov_iterations,
            s->column_solves);
}

static double surface_area(const snapshot *s, int n) /* sum |S_i| = sum |A_k| (Eq. 2) */
{
    double area = 0.0;
    int i;
    for (i = 0; i < n; i++)
        area += sqrt(s->area[3 * i] * s->area[3 * i] + s->area[3 * i + 1] * s->area[3 * i + 1] +
                     s->area[3 * i + 2] * s->area[3 * i + 2]);
    return area;
}

/* After a step of A that returned st (after: A's state after it): its stats,
 * and the volume it reached: under FBF_VOLUME_EXACT |V - target| <= max(2e-12 target, 256 eps
 * largest coordinate area after), and volume_error = (V - target) / target to rounding. (The
 * fuzzer found the last increment aiming at applied + 1 * (target - applied), the target only to
 * an ulp of the larger, and the Newton's rounding floor taken with the area of the increment's
 * start: corpus/api/crash-volume-*.bin.) */
static void check_step(world *w, const call *c, fbf_status st, const snapshot *after)
{
    fbf_step_stats s;
    double V, largest = 0.0, area = 0.0, bound, expected, t = w->target_volume;
    const int ran = c->increments >= 1 && c->increments <= w->max_increments;
    int i;
    stats_of(w->a, &s);
    if (tracing()) trace_stats("A", &s);
    FUZZ_CHECK(s.increments >= 0 && s.rejected >= 0 && s.volume_iterations >= 0 &&
                   s.refactorizations >= 0, "negative stats: %d %d %d %d", s.increments,
               s.rejected, s.volume_iterations, s.refactorizations);
    FUZZ_CHECK(s.max_error >= 0.0, "stats.max_error = %g", s.max_error);
    FUZZ_CHECK(s.krylov_iterations >= 0 && s.column_solves >= 0, "negative stats: %d krylov "
               "iterations, %d column solves", s.krylov_iterations, s.column_solves);
    /* conjugate gradients: nonlinear mode, refactor_iterations > 0, no tools, BLOCK only;
     * columns: linear mode, no tools, a cap of at least one vertex's columns (of a step that
     * ran: one refused for its increments leaves the stats of the step before) */
    FUZZ_CHECK(!ran || s.krylov_iterations == 0 || (!w->linear && w->refactor_iterations > 0 &&
                                            live_count == 0 && w->block && !w->whole_system),
               "%d krylov iterations (linear %d, refactor_iterations %d, %d tools, BLOCK %d)",
               s.krylov_iterations, w->linear, w->refactor_iterations, live_count, w->block);
    FUZZ_CHECK(!ran || s.column_solves == 0 || (w->linear && live_count == 0 &&
                                        w->column_cache_bytes >=
                                            3 * (3 * (size_t)w->n + 2) * sizeof(double)),
               "%d column solves (linear %d, %d tools, column_cache_bytes %lu)", s.column_solves,
               w->linear, live_count, (unsigned long)w->column_cache_bytes);
    FUZZ_CHECK(isfinite(s.volume_error), "after a step (%s) stats.volume_error = %g",
                   fbf_status_string(st), s.volume_error);
    w->stats = s;
    if (w->adaptive && c->increments >= 1 && c->increments <= w->max_increments &&
        s.increments + s.rejected > c->increments) /* charge the attempts it took */
        w->increments_left -= s.increments + s.rejected - c->increments;
    if (st != FBF_OK) return;
    FUZZ_CHECK(s.increments >= 1, "a successful step counted %d increments", s.increments);
    FUZZ_CHECK(isfinite(s.max_error), "a successful step: stats.max_error = %g", s.max_error);
    if (w->adaptive) {
        FUZZ_CHECK(s.increments >= c->increments, "an adaptive step(%d) took %d increments",
                   c->increments, s.increments);
        FUZZ_CHECK(s.increments + s.rejected <= w->max_increments, "an adaptive step took %d + "
                   "%d attempts, max_increments %d", s.increments, s.rejected, w->max_increments);
    } else {
        FUZZ_CHECK(s.increments == c->increments && s.rejected == 0, "step(%d) without a "
                   "tolerance: %d increments, %d rejected", c->increments, s.increments,
                   s.rejected);
    }
    if (w->linear) FUZZ_CHECK(s.refactorizations <= 1, "linear mode: %d refactorizations",
                              s.refactorizations);
    /* a predictor and a corrector per attempt at most */
    FUZZ_CHECK(s.column_solves <= 2 * (s.increments + s.rejected), "%d column solves in %d + %d "
               "attempts", s.column_solves, s.increments, s.rejected);
    V = after->volume;
    w->applied_volume = t;
    if (w->volume_exact) {
        for (i = 0; i < 3 * w->n; i++) largest = fmax(largest, fabs(after->pos[i]));
        area = surface_area(after, w->n);
        bound = fmax(2e-12 * t, 256.0 * DBL_EPSILON * largest * area);
        FUZZ_CHECK(fabs(V - t) <= bound, "FBF_VOLUME_EXACT: after step(%d) the volume is %.17g, "
                   "the target %.17g (relative %.3g, allowed %.3g; largest coordinate %g, area "
                   "%g)", c->increments, V, t, (V - t) / t, bound / t, largest, area);
    }
    expected = (V - t) / t;
    /* under FBF_VOLUME_EXACT the stats take V from the last volume Newton's pass (2c0f1e7), a
     * sum over the faces of its own: to the rounding of a volume of this shape, as above
     * (corpus/api/crash-volume-error-from-newton.bin: 13 ulps of V apart) */
    FUZZ_CHECK(fabs(s.volume_error - expected) <= 4.0 * DBL_EPSILON * (1.0 + fabs(V / t)) +
                   (w->volume_exact ? 256.0 * DBL_EPSILON * largest * area / t : 0.0),
               "stats.volume_error %.17g, (V - target)/target %.17g (V %.17g, target %.17g)",
               s.volume_error, expected, V, t);
}

/* A copy that clone just made of orig (A or B) is orig: the snapshot (the reactions to the bit),
 * the state hash, the stats, the rest volume, the fibers, the fixes, and no message. */
static void check_copy(const world *w, const fbf_body *orig, const fbf_body *copy,
                       const char *who)
{
    static snapshot so, sc;
    fbf_step_stats a, b;
    char where[160];
    double rest;
    int i;
    FUZZ_CHECK(copy != NULL && copy != (const fbf_body *)(const void *)&cloned,
               "%s: a successful clone gave no copy", who);
    take(orig, w->n, &so);
    take(copy, w->n, &sc);
    FUZZ_CHECK(difference(&so, &sc, w->n, where, sizeof where)[0] == '\0',
               "%s: the clone differs from its original: %s", who, where);
    for (i = 0; i < 3 * w->n; i++)
        FUZZ_CHECK(fuzz_same_bits(&so.reaction[i], &sc.reaction[i], sizeof(double)),
                   "%s: the clone's reaction %d is %.17g, its original's %.17g", who, i,
                   sc.reaction[i], so.reaction[i]);
    FUZZ_CHECK(fbf_body_state_hash(copy) == fbf_body_state_hash(orig),
               "%s: the clone's state hash differs", who);
    stats_of(orig, &a);
    stats_of(copy, &b);
    FUZZ_CHECK(same_stats(&a, &b), "%s: the clone's step stats differ from its original's", who);
    rest = fbf_body_rest_volume(copy);
    FUZZ_CHECK(fuzz_same_bits(&rest, &w->rest_volume, sizeof rest), "%s: the clone's rest "
               "volume is %.17g, at create %.17g", who, rest, w->rest_volume);
    FUZZ_CHECK(fbf_body_vertex_count(copy) == w->n, "%s: the clone has %d vertices", who,
               fbf_body_vertex_count(copy));
    FUZZ_CHECK(fbf_body_fiber_count(copy) == fbf_body_fiber_count(orig), "%s: the clone has "
               "%lld fibers, its original %lld", who, (long long)fbf_body_fiber_count(copy),
               (long long)fbf_body_fiber_count(orig));
    FUZZ_CHECK(fbf_body_last_error(copy)[0] == '\0', "%s: the new clone's message is '%s'", who,
               fbf_body_last_error(copy));
    check_fixed(w, copy, who);
}

/* Repeats a call that succeeded on A on A's sibling (see world): with A's allocator and
 * callback, which neither fail nor cancel for it (and its allocations do not move A's count).
 * The sibling agrees with A bit for bit while it shares the factor and no failed call of A
 * made their hidden states differ (w->sibling_exact), else to rounding (and it is dropped when
 * a call fails on it alone). A clone is not repeated: it changes nothing of its original. */
static void repeat_on_sibling(world *w, const call *c, const snapshot *after)
{
    static snapshot s;
    char where[160];
    const fuzz_alloc saved_alloc = *w->alloc;
    const progress_state saved_progress = *w->progress;
    fbf_status st;
    long live;
    if (c->kind == CALL_CLONE) return;
    w->alloc->fail_at = 0;
    w->progress->cancel_at = 0;
    w->progress->last_done = 0;
    w->progress->total = c->increments;
    st = apply_singles(w->sibling, c, w->n);
    live = w->alloc->live;
    *w->alloc = saved_alloc;
    w->alloc->live = live;
    *w->progress = saved_progress;
    if (tracing() && st != FBF_OK)
        fprintf(stderr, "     the sibling: %s: %s\n", fbf_status_string(st),
                fbf_body_last_error(w->sibling));
    if (st != FBF_OK && !w->sibling_exact) { /* rounding decided a test: the sibling goes */
        fbf_body_destroy(w->sibling);
        w->sibling = NULL;
        return;
    }
    FUZZ_CHECK(st == FBF_OK, "%s succeeded on A (a clone) but failed on its original: %s (%s)",
               call_names[c->kind], fbf_status_string(st), fbf_body_last_error(w->sibling));
    if (c->kind == CALL_ADD_TOOL)
        FUZZ_CHECK(added_id == live_tools[live_count - 1], "add_tool: id %d on A, %d on its "
                   "sibling", live_tools[live_count - 1], added_id);
    take(w->sibling, w->n, &s);
    if (w->sibling_exact)
        FUZZ_CHECK(difference(after, &s, w->n, where, sizeof where)[0] == '\0',
                   "after %s (call %d) A, a clone that shares its original's factor, differs "
                   "from the original: %s", call_names[c->kind], w->calls, where);
    else
        FUZZ_CHECK(difference_beyond_rounding(after, &s, w->n, where, sizeof where)[0] == '\0',
                   "after %s (call %d) A, a clone, differs from its original beyond rounding: %s",
                   call_names[c->kind], w->calls, where);
    check_fixed(w, w->sibling, "A's sibling");
    if (c->kind == CALL_STEP && w->sibling_exact) {
        fbf_step_stats ss, sa = w->stats;
        stats_of(w->sibling, &ss);
        if (w->linear && sa.refactorizations <= ss.refactorizations)
            sa.refactorizations = ss.refactorizations;
        FUZZ_CHECK(same_stats(&sa, &ss), "after step (call %d) A's stats differ from its "
                   "sibling's", w->calls);
    }
}

/* Runs c on A, checks the promises, repeats it on B when it succeeded. */
static void run(world *w, const call *c)
{
    static snapshot before, after, twin;
    char where[160];
    const char *name = call_names[c->kind];
    const int too_many = c->kind == CALL_STEP && c->increments > w->max_increments;
    /* with tools an axis no vertex holds may be held by them (or the step fails, SINGULAR) */
    const int singular = ((c->kind == CALL_STEP && c->increments >= 1 && !too_many) ||
                          c->kind == CALL_REFACTOR) && live_count == 0 && axis_unheld(w);
    const int hit_before = w->alloc->hit;
    const int cancel_before = w->progress->hit;
    const long live_before = w->alloc->live;
    fbf_body *copy = NULL; /* a clone's */
    fbf_status st, st_b;
    w->calls++;
    take(w->a, w->n, &before);
    w->progress->last_done = 0;
    w->progress->total = c->increments;
    if (tracing()) trace_call(w, c);
    st = apply(w->a, c);
    if (c->kind == CALL_CLONE) copy = cloned;
    if (tracing()) trace_status(w, st);
    if (c->kind == CALL_REMOVE_TOOL && st == FBF_OK) { /* before take(): the tool is gone */
        int t;
        for (t = 0; t < live_count && live_tools[t] != c->tool_id; t++) continue;
        FUZZ_CHECK(t < live_count, "remove_tool(%d) of no live tool succeeded", c->tool_id);
        for (; t + 1 < live_count; t++) live_tools[t] = live_tools[t + 1];
        live_count--;
        w->removed_id = c->tool_id;
        w->forces_stale = 1;
    }
    take(w->a, w->n, &after);
    FUZZ_CHECK(fuzz_known_status(st), "%s returned the unknown status %d", name, (int)st);
    if (c->kind == CALL_STEP) {
        check_step(w, c, st, &after); /* (progress() checks the callback) */
    } else {
        fbf_step_stats s;
        stats_of(w->a, &s);
        FUZZ_CHECK(same_stats(&s, &w->stats), "%s (%s) changed the step stats", name,
                   fbf_status_string(st));
    }
    if (singular)
        FUZZ_CHECK(st == FBF_E_SINGULAR, "%s with an axis no vertex holds returned %s", name,
                   fbf_status_string(st));
    if (too_many)
        FUZZ_CHECK(st == FBF_E_INVALID_ARGUMENT, "step(%d) with max_increments %d returned %s",
                   c->increments, w->max_increments, fbf_status_string(st));
    if (w->progress->hit && !cancel_before)
        FUZZ_CHECK(st == FBF_E_CANCELLED, "the progress callback cancelled, the step returned %s",
                   fbf_status_string(st));
    else
        FUZZ_CHECK(st != FBF_E_CANCELLED, "FBF_E_CANCELLED without a cancelling callback");
    if (w->alloc->hit && !hit_before && st != FBF_OK)
        FUZZ_CHECK(st == FBF_E_NOMEM, "%s met a failed allocation but returned %s (%s)", name,
                   fbf_status_string(st), fbf_body_last_error(w->a));
    if (c->kind == CALL_CLONE) { /* refused with tools, or a removed tool's forces still on */
        int i, contact_left = 0;
        for (i = 0; i < 3 * w->n; i++) contact_left |= before.contact[i] != 0.0;
        if (c->nulls & 1u)
            FUZZ_CHECK(st == FBF_E_INVALID_ARGUMENT, "clone(body, NULL) returned %s",
                       fbf_status_string(st));
        else if (live_count > 0 || contact_left)
            FUZZ_CHECK(st == FBF_E_UNSUPPORTED, "clone of a body with %d tools (contact forces "
                       "left: %d) returned %s", live_count, contact_left, fbf_status_string(st));
        if (st != FBF_OK && !(c->nulls & 1u))
            FUZZ_CHECK(copy == NULL, "a failed clone (%s) left *copy set", fbf_status_string(st));
        if (st != FBF_OK)
            FUZZ_CHECK(w->alloc->live == live_before, "a failed clone (%s) leaked %ld blocks",
                       fbf_status_string(st), w->alloc->live - live_before);
    }
    { /* the setters and batches of 0.4.0 check their whole input first */
        int entry;
        const int want = expected_status(w, c, &entry);
        if (want >= 0 && !(st == FBF_E_NOMEM && w->alloc->hit && !hit_before))
            FUZZ_CHECK((int)st == want, "%s returned %s, not %s (%s)", name, fbf_status_string(st),
                       fbf_status_string((fbf_status)want), fbf_body_last_error(w->a));
        if (want < 0 && c->kind == CALL_YOUNG) /* NaN and a modulus <= 0: either is right */
            FUZZ_CHECK(st == FBF_E_NOT_FINITE || st == FBF_E_INVALID_ARGUMENT,
                       "set_young(%g, %g, %g) returned %s", c->v[0], c->v[1], c->v[2],
                       fbf_status_string(st));
        if (entry >= 0 && st != FBF_OK && st != FBF_E_NOMEM) { /* it names the entry, vertex */
            char num[16];
            snprintf(num, sizeof num, "%d", entry);
            FUZZ_CHECK(strstr(fbf_body_last_error(w->a), num) != NULL, "%s: the message '%s' "
                       "does not name the bad entry %d", name, fbf_body_last_error(w->a), entry);
            snprintf(num, sizeof num, "%d", c->vertices[entry]);
            FUZZ_CHECK(strstr(fbf_body_last_error(w->a), num) != NULL, "%s: the message '%s' "
                       "does not name the vertex %d of the bad entry %d", name,
                       fbf_body_last_error(w->a), c->vertices[entry], entry);
        }
    }
    if (st != FBF_OK) {
        /* A failed call leaves A bit for bit as it was, its factor included (src/body_step.c:
         * a failed step or refactor puts back the factor it started with), so A and its twin
         * stay equal bit for bit in every solver and mode, with or without tools */
        check_fixed(w, w->a, "A");
        FUZZ_CHECK(fbf_body_last_error(w->a)[0] != '\0', "%s failed (%s) without a message",
                   name, fbf_status_string(st));
        FUZZ_CHECK(difference(&before, &after, w->n, where, sizeof where)[0] == '\0',
                   "%s failed (%s: %s) but changed the body: %s", name, fbf_status_string(st),
                   fbf_body_last_error(w->a), where);
        return;
    }
    FUZZ_CHECK(fbf_body_last_error(w->a)[0] == '\0', "%s succeeded, last_error '%s'", name,
               fbf_body_last_error(w->a));
    check_finite(&after, w->n, name);
    if (c->kind == CALL_FIX) w->fixed[c->vertex] = c->axes;
    if (c->kind == CALL_FIX_MANY) {
        int k;
        for (k = 0; k < c->count; k++) w->fixed[c->vertices[k]] = c->axes;
    }
    if (c->kind == CALL_YOUNG) memcpy(w->young, c->v, sizeof w->young);
    if (c->kind == CALL_SURFACE_TENSION) w->gamma = c->v[0];
    if (c->kind == CALL_DENSITY) w->density = c->v[0];
    check_fixed(w, w->a, "A");
    if (changes_nothing(c->kind))
        FUZZ_CHECK(difference(&before, &after, w->n, where, sizeof where)[0] == '\0',
                   "%s succeeded but changed the body: %s", name, where);
    if (c->kind == CALL_CLONE) { /* A's clone becomes A (its original, the sibling or gone) */
        FUZZ_CHECK(live_count == 0, "clone of a body with %d tools succeeded", live_count);
        check_copy(w, w->a, copy, "A");
        if (c->keep) {
            fbf_body_destroy(w->sibling);
            w->sibling = w->a;
            w->sibling_exact = w->block;
        } else {
            fbf_body_destroy(w->a);
        }
        w->a = copy;
        take(w->a, w->n, &after);
    }
    if (c->kind == CALL_ADD_TOOL) {
        int t;
        FUZZ_CHECK(!(c->nulls & 3u), "add_tool with a NULL def or id succeeded");
        FUZZ_CHECK(added_id >= 0, "add_tool gave the id %d", added_id);
        for (t = 0; t < live_count; t++)
            FUZZ_CHECK(live_tools[t] != added_id, "add_tool gave the id %d of a live tool",
                       added_id);
        live_tools[live_count++] = added_id;
        if (added_id >= w->tool_slots) w->tool_slots = added_id + 1;
        take(w->a, w->n, &after); /* with the new tool's contact (zero) */
        for (t = 0; t < 3; t++)
            FUZZ_CHECK(after.tool[live_count - 1].force[t] == 0.0, "a new tool has a force");
        FUZZ_CHECK(after.tool[live_count - 1].active_vertices == 0, "a new tool is active");
    }
    if (c->kind == CALL_TOOL_POSE) {
        int t;
        for (t = 0; t < live_count && live_tools[t] != c->tool_id; t++) continue;
        FUZZ_CHECK(t < live_count && !(c->nulls & 3u), "set_tool_pose(%d%s) succeeded",
                   c->tool_id, c->nulls & 3u ? ", NULL" : "");
    }
    if (c->kind == CALL_VOLUME) {
        FUZZ_CHECK(isfinite(c->v[0]) && c->v[0] > 0.0, "set_volume(%g) succeeded", c->v[0]);
        w->target_volume = c->v[0];
    }
    if (c->kind == CALL_DISPLACEMENT) w->support_moves[c->vertex] = 1;
    if (c->kind == CALL_STEP && w->eliminate) { /* a fixed axis stays where it is held: exactly
        when refactored, to rounding as a constraint on the factor (src/constraints.c) */
        double scale = 0.0;
        int i, d;
        for (i = 0; i < 3 * w->n; i++) scale = fmax(scale, fabs(after.pos[i]));
        for (i = 0; i < w->n; i++)
            for (d = 0; d < 3 && !w->support_moves[i]; d++)
                FUZZ_CHECK(!(w->fixed[i] & (1u << d)) ||
                               fabs(after.pos[3 * i + d] - before.pos[3 * i + d]) <= 1e-9 * scale,
                           "ELIMINATE: vertex %d, fixed in %c, moved from %.17g to %.17g in a step",
                           i, "xyz"[d], before.pos[3 * i + d], after.pos[3 * i + d]);
        memset(w->support_moves, 0, sizeof w->support_moves);
    }
    if (c->kind == CALL_RESET) memset(w->support_moves, 0, sizeof w->support_moves);
    if (c->kind == CALL_STEP) { /* a vertex the host fixes in every axis is never a contact
                                    (since 0.6.0 one fixed in some is pushed along the others) */
        int i;
        w->forces_stale = 0;
        for (i = 0; i < w->n; i++)
            FUZZ_CHECK(w->fixed[i] != 7u || (after.contact[3 * i] == 0.0 &&
                                        after.contact[3 * i + 1] == 0.0 &&
                                        after.contact[3 * i + 2] == 0.0),
                       "after a step vertex %d, fixed in %u, has the contact force %g %g %g", i,
                       w->fixed[i], after.contact[3 * i], after.contact[3 * i + 1],
                       after.contact[3 * i + 2]);
    }
    if (c->kind == CALL_RESET) {
        FUZZ_CHECK(fuzz_same_bits(after.pos, after.rest, 3 * (size_t)w->n * sizeof(double)),
                   "reset did not give the rest shape");
        FUZZ_CHECK(after.pressure == 0.0, "reset left P = %g", after.pressure);
        FUZZ_CHECK(fuzz_all_zero(after.contact, 3 * (size_t)w->n * sizeof(double)) &&
                       fuzz_all_zero(after.reaction, 3 * (size_t)w->n * sizeof(double)),
                   "reset left contact forces or reactions");
        FUZZ_CHECK(fuzz_same_bits(&after.volume, &w->rest_volume, sizeof(double)),
                   "reset: volume %.17g, rest volume %.17g", after.volume, w->rest_volume);
        w->target_volume = w->applied_volume = w->rest_volume; /* and the target */
        w->forces_stale = 1; /* the contact forces go, the tools' sums stay */
    }
    if (w->sibling) repeat_on_sibling(w, c, &after);
    st_b = apply_singles(w->b, c, w->n);
    FUZZ_CHECK(st_b == FBF_OK, "%s succeeded on A but failed on its twin%s: %s (%s)", name,
               c->singles ? " (as single calls)" : "", fbf_status_string(st_b),
               fbf_body_last_error(w->b));
    if (c->kind == CALL_CLONE) { /* B's clone becomes B */
        check_copy(w, w->b, cloned, "B");
        fbf_body_destroy(w->b);
        w->b = cloned;
    }
    check_fixed(w, w->b, "B");
    if (c->kind == CALL_ADD_TOOL)
        FUZZ_CHECK(added_id == live_tools[live_count - 1], "add_tool: id %d on A, %d on its twin",
                   live_tools[live_count - 1], added_id);
    take(w->b, w->n, &twin);
    FUZZ_CHECK(difference(&after, &twin, w->n, where, sizeof where)[0] == '\0',
                   "after %s (call %d) the body that saw the failed calls differs from its twin%s: "
                   "%s", name, w->calls, c->singles ? " (which got the single calls)" : "", where);
    if (c->kind == CALL_STEP) {
        fbf_step_stats sb, sa = w->stats;
        stats_of(w->b, &sb);
        if (tracing()) trace_stats("B", &sb);
        FUZZ_CHECK(same_stats(&sa, &sb), "after step (call %d) A's stats (%d %d %d %d %.17g "
                   "%.17g) differ from its twin's (%d %d %d %d %.17g %.17g)", w->calls,
                   w->stats.increments, w->stats.rejected, w->stats.volume_iterations,
                   w->stats.refactorizations, w->stats.max_error, w->stats.volume_error,
                   sb.increments, sb.rejected, sb.volume_iterations, sb.refactorizations,
                   sb.max_error, sb.volume_error);
    }
}

/* The calls of 0.5.0: fixed axes as the calls made them, the body as a mesh of its positions
 * and triangles (a failing allocator leaves the mesh zeroed), NULLs refused. */
static void mesh_read_outs(world *w, const snapshot *s0)
{
    static unsigned axes[MAX_VERTICES];
    static int tri[3 * MAX_TRIANGLES];
    const int f = fbf_body_triangle_count(w->a);
    fbf_mesh m;
    int i;
    FUZZ_CHECK(f >= 4 && f <= MAX_TRIANGLES, "triangle_count %d", f);
    FUZZ_CHECK(fbf_body_get_fixed(w->a, axes) == FBF_OK, "get_fixed failed");
    for (i = 0; i < w->n; i++)
        FUZZ_CHECK(axes[i] == w->fixed[i], "get_fixed[%d] = %u, the calls fixed %u", i, axes[i],
                   w->fixed[i]);
    FUZZ_CHECK(fbf_body_get_triangles(w->a, tri) == FBF_OK, "get_triangles failed");
    FUZZ_CHECK(fbf_body_to_mesh(w->a, NULL, &m) == FBF_OK, "to_mesh failed");
    FUZZ_CHECK(m.vertex_count == w->n && m.triangle_count == f &&
                   fuzz_same_bits(m.positions, s0->pos, 3 * (size_t)w->n * sizeof(double)) &&
                   memcmp(m.triangles, tri, 3 * (size_t)f * sizeof(int)) == 0,
               "to_mesh differs from the positions and triangles");
    fbf_mesh_free(&m);
    FUZZ_CHECK(fbf_body_get_triangles(NULL, tri) == FBF_E_INVALID_ARGUMENT &&
                   fbf_body_get_fixed(w->a, NULL) == FBF_E_INVALID_ARGUMENT &&
                   fbf_body_to_mesh(w->a, NULL, NULL) == FBF_E_INVALID_ARGUMENT &&
                   fbf_body_triangle_count(NULL) == 0,
               "a NULL given to the calls of 0.5.0 was not refused");
}

/* The read-outs: const, consistent, finite. */
static void read_outs(world *w)
{
    static snapshot s0, s1;
    static float pf[3 * MAX_VERTICES];
    const long long n = w->n;
    long long fibers;
    fbf_timings t;
    fbf_step_stats st;
    double rest;
    char where[160];
    int i;
    take(w->a, w->n, &s0);
    FUZZ_CHECK(fbf_body_get_positions_f(w->a, pf) == FBF_OK, "get_positions_f failed");
    for (i = 0; i < 3 * w->n; i++)
        FUZZ_CHECK(pf[i] == (float)s0.pos[i], "positions_f[%d] = %g, positions %g", i, pf[i],
                   s0.pos[i]);
    FUZZ_CHECK(fbf_body_get_timings(w->a, &t) == FBF_OK, "get_timings failed");
    FUZZ_CHECK(t.assembly >= 0 && t.factor >= 0 && t.solve >= 0, "negative timings");
    FUZZ_CHECK(fbf_body_vertex_count(w->a) == w->n, "vertex_count %d", fbf_body_vertex_count(w->a));
    fibers = (long long)fbf_body_fiber_count(w->a);
    FUZZ_CHECK(fibers >= 0 && fibers <= n * (n - 1) / 2, "fiber_count %lld of %lld vertices",
               fibers, n);
    FUZZ_CHECK(fibers == (long long)fbf_body_fiber_count(w->b),
               "fiber_count %lld, twin %lld", fibers, (long long)fbf_body_fiber_count(w->b));
    FUZZ_CHECK(fbf_body_get_positions(w->a, NULL) != FBF_OK, "get_positions(NULL) succeeded");
    FUZZ_CHECK(fbf_body_get_displacements(w->a, NULL) != FBF_OK, "get_displacements(NULL)");
    FUZZ_CHECK(fbf_body_get_vertex_areas(w->a, NULL) != FBF_OK, "get_vertex_areas(NULL)");
    FUZZ_CHECK(fbf_body_get_positions_f(w->a, NULL) != FBF_OK, "get_positions_f(NULL)");
    FUZZ_CHECK(fbf_body_get_timings_sized(w->a, &t, 0) != FBF_OK, "get_timings_sized(0)");
    stats_of(w->a, &st);
    FUZZ_CHECK(same_stats(&st, &w->stats), "the read-outs changed the stats");
    rest = fbf_body_rest_volume(w->a);
    FUZZ_CHECK(fuzz_same_bits(&rest, &w->rest_volume, sizeof rest), "rest volume %.17g, at "
               "create %.17g", rest, w->rest_volume);
    FUZZ_CHECK(isnan(fbf_body_rest_volume(NULL)), "fbf_body_rest_volume(NULL) is not NaN");
    FUZZ_CHECK(fbf_body_set_volume(NULL, 1.0) != FBF_OK, "set_volume(NULL body) succeeded");
    { /* the calls of 0.4.0 on no body */
        static const double young[3] = {1.0, 1.0, 1.0}, f[3] = {0.0, 0.0, 0.0};
        const int v = 0;
        fbf_body *copy = w->a;
        FUZZ_CHECK(fbf_body_refactor(NULL) == FBF_E_INVALID_ARGUMENT, "refactor(NULL)");
        FUZZ_CHECK(fbf_body_set_young(NULL, young) == FBF_E_INVALID_ARGUMENT, "set_young(NULL)");
        FUZZ_CHECK(fbf_body_set_surface_tension(NULL, 0.0) == FBF_E_INVALID_ARGUMENT,
                   "set_surface_tension(NULL)");
        FUZZ_CHECK(fbf_body_set_density(NULL, 1.0) == FBF_E_INVALID_ARGUMENT,
                   "set_density(NULL)");
        FUZZ_CHECK(fbf_body_set_forces(NULL, 1, &v, f) == FBF_E_INVALID_ARGUMENT,
                   "set_forces(NULL)");
        FUZZ_CHECK(fbf_body_clear_forces(NULL) == FBF_E_INVALID_ARGUMENT, "clear_forces(NULL)");
        FUZZ_CHECK(fbf_body_fix_many(NULL, 1, &v, FBF_AXIS_ALL) == FBF_E_INVALID_ARGUMENT,
                   "fix_many(NULL)");
        FUZZ_CHECK(fbf_body_clone(NULL, &copy) == FBF_E_INVALID_ARGUMENT && copy == NULL,
                   "clone(NULL, &copy) returned a copy or not INVALID_ARGUMENT");
        FUZZ_CHECK(fbf_body_is_fixed(NULL, 0) == 0, "is_fixed(NULL)");
        if (w->sibling && w->sibling_exact)
            FUZZ_CHECK(fibers == (long long)fbf_body_fiber_count(w->sibling),
                       "fiber_count %lld, A's sibling %lld", fibers,
                       (long long)fbf_body_fiber_count(w->sibling));
    }
    mesh_read_outs(w, &s0);
    take(w->a, w->n, &s1);
    FUZZ_CHECK(difference(&s0, &s1, w->n, where, sizeof where)[0] == '\0',
               "the read-outs changed the body: %s", where);
}

/* The tools' read-outs: const, consistent (each tool's force is minus the sum of the contact
 * forces, one tool per vertex), the same on the twin, bad ids and NULL refused. */
static void tool_read_outs(world *w)
{
    static snapshot s0, s1;
    static double contact[3 * MAX_VERTICES];
    const int bad_ids[4] = {-1, w->tool_slots, INT_MAX, INT_MIN};
    fbf_tool_contact tc;
    double sum[3] = {0.0, 0.0, 0.0}, scale = 0.0;
    char where[160];
    int i, k, active = 0;
    take(w->a, w->n, &s0);
    for (i = 0; i < w->n; i++)
        for (k = 0; k < 3; k++) {
            sum[k] += s0.contact[3 * i + k];
            scale += fabs(s0.contact[3 * i + k]);
        }
    for (i = 0; i < live_count; i++) {
        active += s0.tool[i].active_vertices;
        for (k = 0; k < 3; k++) sum[k] += s0.tool[i].force[k];
    }
    if (tracing())
        for (i = 0; i < live_count; i++)
            fprintf(stderr, "     tool %d: force %g %g %g, area %g, mean pressure %g, %d active, "
                    "%d iterations\n", live_tools[i], s0.tool[i].force[0], s0.tool[i].force[1],
                    s0.tool[i].force[2], s0.tool[i].area, s0.tool[i].mean_pressure,
                    s0.tool[i].active_vertices, s0.tool[i].iterations);
    FUZZ_CHECK(active <= w->n, "%d active vertices of %d", active, w->n);
    if (!w->forces_stale) /* after remove_tool or reset, until a step */
        for (k = 0; k < 3; k++)
            FUZZ_CHECK(fabs(sum[k]) <= 1e-9 * scale, "the tools' forces and the contact forces "
                       "do not balance in %c: %g (of %g)", "xyz"[k], sum[k], scale);
    for (i = 0; i < 4; i++) {
        int t, live = 0;
        for (t = 0; t < live_count; t++) live |= live_tools[t] == bad_ids[i];
        if (!live)
            FUZZ_CHECK(fbf_body_get_tool_contact(w->a, bad_ids[i], &tc) != FBF_OK,
                       "get_tool_contact(%d) of no tool succeeded", bad_ids[i]);
    }
    if (live_count > 0) {
        FUZZ_CHECK(fbf_body_get_tool_contact(w->a, live_tools[0], NULL) != FBF_OK,
                   "get_tool_contact(NULL) succeeded");
        FUZZ_CHECK(fbf_body_get_tool_contact(NULL, live_tools[0], &tc) != FBF_OK,
                   "get_tool_contact(NULL body) succeeded");
    }
    FUZZ_CHECK(fbf_body_get_contact_forces(w->a, NULL) != FBF_OK, "get_contact_forces(NULL)");
    FUZZ_CHECK(fbf_body_get_reactions(w->a, NULL) != FBF_OK, "get_reactions(NULL)");
    FUZZ_CHECK(fbf_body_get_contact_forces(NULL, contact) != FBF_OK,
               "get_contact_forces(NULL body)");
    FUZZ_CHECK(fbf_body_get_reactions(NULL, contact) != FBF_OK, "get_reactions(NULL body)");
    take(w->a, w->n, &s1);
    FUZZ_CHECK(difference(&s0, &s1, w->n, where, sizeof where)[0] == '\0',
               "the tool read-outs changed the body: %s", where);
    take(w->b, w->n, &s1);
    FUZZ_CHECK(difference(&s0, &s1, w->n, where, sizeof where)[0] == '\0',
               "the tool read-outs differ on the twin: %s", where);
}

/* ---------------------------------------------------------------------------------------------
 * The mesh and the def.
 */

/* kind = byte % 4: octahedron (6 vertices), icosphere(byte & 1) (12 or 42), torus (3..6 segments
 * x 3..6 rings), dome (3..8 segments, 2..3 rings: at most 42 vertices); a size from positive();
 * then up to 7 coordinates moved by value() * size (byte p: p & 1, count (p >> 1) % 8). */
static fbf_status make_mesh(reader *r, fbf_mesh *m, double *size)
{
    const unsigned kind = u8(r) % 4u;
    const double radius = positive(r);
    fbf_status st;
    unsigned p, k;
    *size = radius;
    switch (kind) {
    case 0: st = fbf_mesh_octahedron(radius, NULL, m); break;
    case 1: st = fbf_mesh_icosphere((int)(u8(r) & 1u), radius, NULL, m); break;
    case 2: {
        const unsigned b = u8(r);
        const double minor = b >= 0xF8 ? value(r) : radius * (1.0 + b % 9u) / 10.0;
        const int segments = 3 + (int)(u8(r) % 4u), rings = 3 + (int)(u8(r) % 4u);
        st = fbf_mesh_torus(radius, minor, segments, rings, NULL, m);
        break;
    }
    default: {
        const int segments = 3 + (int)(u8(r) % 6u), rings = 2 + (int)(u8(r) % 2u);
        const unsigned b = u8(r);
        const double height = b >= 0xF8 ? value(r) : radius * (1.0 + b % 20u) / 10.0;
        st = fbf_mesh_dome(segments, rings, radius, height, NULL, m);
        break;
    }
    }
    FUZZ_CHECK(fuzz_known_status(st), "generator status %d", (int)st);
    if (st != FBF_OK) {
        FUZZ_CHECK(fuzz_all_zero(m, sizeof *m), "a failed generator left the mesh non-zero");
        return st;
    }
    FUZZ_CHECK(m->vertex_count >= 4 && m->vertex_count <= MAX_VERTICES, "%d vertices",
               m->vertex_count);
    p = u8(r);
    if (p & 1u)
        for (k = 0; k < (p >> 1) % 8u; k++) {
            const unsigned v = u8(r) % (unsigned)m->vertex_count, c = u8(r) % 3u;
            m->positions[3 * v + c] += value(r) * radius;
        }
    return FBF_OK;
}

static double exponential_alpha;

/* The fields of 0.3.0 (issue 11), read when the mode byte's bit 1 asks for them: volume and
 * stepping (b & 1, or for b >= 0xF0 the invalid (int)b - 0xF3, -3 .. 12), tolerance (byte % 4:
 * 0, positive() twice, value()), max_increment_displacement (byte % 4: the default 1,
 * positive(), INFINITY, value()). */
static void make_def_0_3(reader *r, fbf_body_def *def)
{
    unsigned b = u8(r);
    def->volume = (fbf_volume)(b >= 0xF0 ? (int)b - 0xF3 : (int)(b & 1u));
    b = u8(r);
    def->stepping = (fbf_stepping)(b >= 0xF0 ? (int)b - 0xF3 : (int)(b & 1u));
    switch (u8(r) % 4u) {
    case 0: def->tolerance = 0.0; break;
    case 3: def->tolerance = value(r); break; /* negative, NaN, inf, ... */
    default: def->tolerance = positive(r);
    }
    switch (u8(r) % 4u) {
    case 0: break; /* the default, 1 */
    case 1: def->max_increment_displacement = positive(r); break;
    case 2: def->max_increment_displacement = INFINITY; break;
    default: def->max_increment_displacement = value(r); /* 0, negative, NaN, ... */
    }
}

/* The fields of 0.4.0 (issue 13), read when the mode byte's bits 2-3 are 01: refactor_iterations
 * (a byte b: below 0xF0 by b % 4 0, 1, 2 + (b >> 2) % 7, the default; from 0xF0 by b & 3 -1,
 * INT_MIN, INT_MAX, 1000) and column_cache_bytes (a byte by % 8: 0, 1, one vertex's columns less
 * a byte, one vertex's, two, three and 7 bytes, the default, SIZE_MAX; a vertex's columns are
 * 3 (3N + 2) doubles, src/columns.c). */
static void make_def_0_4(reader *r, fbf_body_def *def, int n)
{
    const size_t block = 3 * (3 * (size_t)n + 2) * sizeof(double);
    unsigned b = u8(r);
    if (b >= 0xF0) {
        const int bad[4] = {-1, INT_MIN, INT_MAX, 1000};
        def->refactor_iterations = bad[b & 3u];
    } else {
        switch (b % 4u) {
        case 0: def->refactor_iterations = 0; break;
        case 1: def->refactor_iterations = 1; break;
        case 2: def->refactor_iterations = 2 + (int)((b >> 2) % 7u); break;
        default: break; /* FBF_DEFAULT_REFACTOR_ITERATIONS */
        }
    }
    switch (u8(r) % 8u) {
    case 0: def->column_cache_bytes = 0; break;
    case 1: def->column_cache_bytes = 1; break;
    case 2: def->column_cache_bytes = block - 1; break;
    case 3: def->column_cache_bytes = block; break;
    case 4: def->column_cache_bytes = 2 * block; break;
    case 5: def->column_cache_bytes = 3 * block + 7; break;
    case 6: break; /* FBF_DEFAULT_COLUMN_CACHE_BYTES */
    default: def->column_cache_bytes = (size_t)-1;
    }
}

/* The def's fields in this order (see README.md): flags byte (bit 0 isotropic young, 1
 * cull_concave, 2 recull_each_step, 3 fixed_stiffness given, 4 young_law exponential, 5 an
 * allocation of A's create fails, 6 struct_size from a table, 7 max_increments), young x (y, z),
 * surface_tension, density, mode (bit 1: the 0.3.0 fields follow at the end; bits 2-3 = 01: the
 * 0.4.0 fields after them, and the calls are read % 25), solver, bc, fiber_cutoff, then the
 * optional fields the flags asked for, then the 0.3.0 fields, then the 0.4.0 ones. n: the mesh's
 * vertices. *fields_0_4: whether the 0.4.0 fields were read. */
static unsigned make_def(reader *r, fbf_body_def *def, double size, int n, long *fail_at,
                         int *fields_0_4)
{
    static fbf_solver available[5];
    int count = 0, s;
    const unsigned flags = u8(r);
    unsigned b, fields_0_3;
    for (s = FBF_SOLVER_AUTO; s <= FBF_SOLVER_SPARSE_LU; s++)
        if (fbf_solver_available((fbf_solver)s)) available[count++] = (fbf_solver)s;
    def->young[0] = positive(r);
    def->young[1] = flags & 1u ? def->young[0] : positive(r);
    def->young[2] = flags & 1u ? def->young[0] : positive(r);
    switch (u8(r) % 4u) { /* surface_tension: 0, positive() twice, value() */
    case 0: def->surface_tension = 0.0; break;
    case 3: def->surface_tension = value(r); break;
    default: def->surface_tension = positive(r);
    }
    switch (u8(r) % 4u) { /* density: 0, 1, positive(), value() */
    case 0: def->density = 0.0; break;
    case 1: def->density = 1.0; break;
    case 2: def->density = positive(r); break;
    default: def->density = value(r);
    }
    b = u8(r); /* mode: b & 1, or for b >= 0xF0 the invalid (int)b - 0xF0 + 2; b < 0xF0 with
                  bit 1: the 0.3.0 fields follow at the end of the def */
    def->mode = (fbf_mode)(b >= 0xF0 ? (int)b - 0xF0 + 2 : (int)(b & 1u));
    fields_0_3 = b < 0xF0 && (b & 2u);
    /* bits 2-3 = 01, not bit 2 alone: corpus/api/crash-contact-reserve-nomem.bin, written
       before 0.4.0, has the mode byte 0x3D */
    *fields_0_4 = b < 0xF0 && ((b >> 2) & 3u) == 1u;
    /* bit 4 with the 0.4.0 fields: the calls of 0.8.0 too (% 28); no file of corpus/api/
       written before has it (FBF_FUZZ_TRACE prints "calls of 0.8.0") */
    if (*fields_0_4 && (b & 16u)) *fields_0_4 = 2;
    b = u8(r); /* solver: one of those this build has, or (int)b - 0xF3 (-3 .. 12) */
    def->solver = b >= 0xF0 ? (fbf_solver)((int)b - 0xF3) : available[b % (unsigned)count];
    b = u8(r); /* bc: b & 1, or (int)b - 0xF3 */
    def->bc = (fbf_bc)(b >= 0xF0 ? (int)b - 0xF3 : (int)(b & 1u));
    switch (u8(r) % 4u) { /* fiber_cutoff: 0, size * (0.5 .. 2.375), positive(), value() */
    case 0: def->fiber_cutoff = 0.0; break;
    case 1: def->fiber_cutoff = size * (0.5 + (u8(r) % 16u) / 8.0); break;
    case 2: def->fiber_cutoff = positive(r); break;
    default: def->fiber_cutoff = value(r);
    }
    def->cull_concave = (flags >> 1) & 1u;
    def->recull_each_step = (flags >> 2) & 1u;
    if (flags & 8u) def->fixed_stiffness = u8(r) & 1u ? value(r) : positive(r);
    if (flags & 16u) { /* alpha = (int8) byte / 16, -8 .. 8 */
        exponential_alpha = (double)(int8_t)u8(r) / 16.0;
        def->young_law = fbf_young_exponential;
        def->young_law_user = &exponential_alpha;
    }
    *fail_at = flags & 32u ? 1 + (long)u8(r) : 0;
    if (flags & 64u) { /* struct_size: short, exact or too large */
        const size_t sizes[8] = {0, offsetof(fbf_body_def, vertex_count),
                                 offsetof(fbf_body_def, vertex_count) + sizeof(int),
                                 offsetof(fbf_body_def, young), offsetof(fbf_body_def, mode),
                                 sizeof *def, sizeof *def + 8, (size_t)1 << 21};
        def->struct_size = sizes[u8(r) % 8u];
    }
    if (flags & 128u) { /* max_increments: 1 + m % 8, or from 0xF0 (int)m - 0xF4 (-4 .. 11) */
        const unsigned m = u8(r);
        def->max_increments = m < 0xF0 ? 1 + (int)(m % 8u) : (int)m - 0xF4;
    }
    if (fields_0_3) {
        make_def_0_3(r, def);
        /* adaptive steps make up to max_increments attempts: bound the default 10^6 */
        if (!(flags & 128u) && def->tolerance > 0.0) def->max_increments = 64;
    }
    if (*fields_0_4) make_def_0_4(r, def, n);
    return flags;
}

/* ---------------------------------------------------------------------------------------------
 * The sequence: op = byte % 17 (README.md; % 13 before the tools).
 */
static void displacement_call(world *w, reader *r, call *c)
{
    const unsigned sel = u8(r);
    int k;
    c->kind = CALL_DISPLACEMENT;
    c->vertex = vertex(r, w->n);
    vec3(r, c->v);
    if (c->vertex < 0 || c->vertex >= w->n) return;
    if (sel & 2u) { /* relative to where the vertex is now */
        static double disp[3 * MAX_VERTICES];
        FUZZ_CHECK(fbf_body_get_displacements(w->a, disp) == FBF_OK, "get_displacements");
        for (k = 0; k < 3; k++) c->v[k] += disp[3 * c->vertex + k];
    }
    if (sel & 1u) /* nothing on the free axes: may succeed */
        for (k = 0; k < 3; k++)
            if (!(w->fixed[c->vertex] & (1u << k))) c->v[k] = 0.0;
}

/* Fixes a support: the lowest vertex in z, all axes; sel & 1 also the highest; sel & 2 the
 * lowest in x on the axes (sel >> 2) & 7. */
static void support(world *w, reader *r)
{
    const unsigned sel = u8(r);
    static double pos[3 * MAX_VERTICES];
    int i, lo = 0, hi = 0, west = 0;
    call c;
    memset(&c, 0, sizeof c);
    FUZZ_CHECK(fbf_body_get_positions(w->a, pos) == FBF_OK, "get_positions");
    for (i = 1; i < w->n; i++) {
        if (pos[3 * i + 2] < pos[3 * lo + 2]) lo = i;
        if (pos[3 * i + 2] > pos[3 * hi + 2]) hi = i;
        if (pos[3 * i] < pos[3 * west]) west = i;
    }
    c.kind = CALL_FIX;
    c.vertex = lo;
    c.axes = FBF_AXIS_ALL;
    run(w, &c);
    if (sel & 1u) {
        c.vertex = hi;
        run(w, &c);
    }
    if (sel & 2u) {
        c.vertex = west;
        c.axes = (sel >> 2) & 7u;
        run(w, &c);
    }
}

/* A target volume: b < 0x80 the rest volume times 1 + (b - 0x40) / 1024 (0.9375 .. 1.062);
 * b < 0xE0 times 0.25 + (b - 0x80) / 32 (0.25 .. 3.22); b < 0xF0 by b & 15: the rest volume,
 * A's volume now, 0, -rest, NaN, inf, -inf, DBL_MIN, the smallest subnormal, rest * 1e6,
 * rest * 1e-6, -0, rest * (1 + 1e-12), rest * 1e3, rest * 1e-3, DBL_MAX; else value(). */
static double target_volume(const world *w, reader *r)
{
    const unsigned b = u8(r);
    const double rest = w->rest_volume;
    if (b < 0x80) return rest * (1.0 + ((double)b - 64.0) / 1024.0);
    if (b < 0xE0) return rest * (0.25 + ((double)b - 128.0) / 32.0);
    if (b >= 0xF0) return value(r);
    switch (b & 15u) {
    case 0: return rest;
    case 1: return fbf_body_volume(w->a);
    case 2: return 0.0;
    case 3: return -rest;
    case 4: return NAN;
    case 5: return INFINITY;
    case 6: return -INFINITY;
    case 7: return DBL_MIN;
    case 8: return 4.9406564584124654e-324;
    case 9: return rest * 1e6;
    case 10: return rest * 1e-6;
    case 11: return -0.0;
    case 12: return rest * (1.0 + 1e-12);
    case 13: return rest * 1e3;
    case 14: return rest * 1e-3;
    default: return DBL_MAX;
    }
}

/* A batch (set_forces, fix_many): a byte b below 0xF0 gives b % 6 entries (0 .. 5) and, with
 * (b / 6) & 1, the twin gets the single calls instead (set_force, fix per entry); from 0xF0 by
 * b & 7: the count -1, INT_MIN, 2 with NULL vertices, 2 with NULL forces (fix_many: NULL
 * vertices), 0 with both NULL (valid), 1 with both NULL, 6 entries, 1 entry as single calls.
 * Then, unless an array is NULL, each entry: a vertex() and, for set_forces, 3 value() (NaN,
 * inf: refused); then fix_many's axes(). */
static void batch_call(world *w, reader *r, call *c, call_kind kind)
{
    const unsigned b = u8(r);
    int k, entries = 1;
    c->kind = kind;
    if (b < 0xF0) {
        c->count = (int)(b % 6u);
        c->singles = (int)((b / 6u) & 1u);
    } else {
        switch (b & 7u) {
        case 0: c->count = -1; break;
        case 1: c->count = INT_MIN; break;
        case 2: c->count = 2, c->nulls = 1u; break;
        case 3: c->count = 2, c->nulls = kind == CALL_FORCES ? 2u : 1u; break;
        case 4: c->count = 0, c->nulls = 3u; break;
        case 5: c->count = 1, c->nulls = 3u; break;
        case 6: c->count = MAX_BATCH; break;
        default: c->count = 1, c->singles = 1; break;
        }
    }
    if (c->count <= 0 || c->nulls) entries = 0; /* (a NULL array: vertex 0, zero forces) */
    for (k = 0; entries && k < c->count; k++) {
        c->vertices[k] = vertex(r, w->n);
        if (kind == CALL_FORCES) vec3(r, c->forces + 3 * k);
    }
    if (kind == CALL_FIX_MANY) c->axes = axes(r);
}

/* set_young: a byte s, from 0xF0 a NULL young; else by s % 4 the moduli in use, one positive()
 * for the three, three positive(), three value() (0, negative, NaN, inf: refused). */
static void young_call(const world *w, reader *r, call *c)
{
    const unsigned s = u8(r);
    int k;
    c->kind = CALL_YOUNG;
    if (s >= 0xF0) {
        c->nulls = 1u;
        return;
    }
    switch (s % 4u) {
    case 0: memcpy(c->v, w->young, sizeof c->v); break;
    case 1: c->v[0] = c->v[1] = c->v[2] = positive(r); break;
    case 2:
        for (k = 0; k < 3; k++) c->v[k] = positive(r);
        break;
    default: vec3(r, c->v);
    }
}

/* set_surface_tension, set_density: a byte by % 4: 0, the value in use, positive(), value(). */
static void constant_call(const world *w, reader *r, call *c, call_kind kind)
{
    c->kind = kind;
    switch (u8(r) % 4u) {
    case 0: c->v[0] = 0.0; break;
    case 1: c->v[0] = kind == CALL_DENSITY ? w->density : w->gamma; break;
    case 2: c->v[0] = positive(r); break;
    default: c->v[0] = value(r);
    }
}

/* A tool's length: t < 0xC0 the mesh size times (1 + t % 32) / 16 (1/16 .. 2); t < 0xF0 by
 * t & 15: 0, -size, NaN, inf, 1e300, DBL_MIN, size 1e-9, size 1e6, -0, 1e-300, -inf,
 * size 1e-3, size 10, size 100, DBL_MAX, the smallest subnormal; else value(). */
static double tool_length(const world *w, reader *r)
{
    const unsigned t = u8(r);
    const double size = w->size;
    if (t < 0xC0) return size * (1.0 + (double)(t % 32u)) / 16.0;
    if (t >= 0xF0) return value(r);
    switch (t & 15u) {
    case 0: return 0.0;
    case 1: return -size;
    case 2: return NAN;
    case 3: return INFINITY;
    case 4: return 1e300;
    case 5: return DBL_MIN;
    case 6: return size * 1e-9;
    case 7: return size * 1e6;
    case 8: return -0.0;
    case 9: return 1e-300;
    case 10: return -INFINITY;
    case 11: return size * 1e-3;
    case 12: return size * 10.0;
    case 13: return size * 100.0;
    case 14: return DBL_MAX;
    default: return 4.9406564584124654e-324;
    }
}

/* A pose near the body: per axis a byte b < 0xF0 gives the mesh's centre + (b / 239 * 2 - 1) *
 * 1.5 size, else value(); then a rotation byte q: q < 0x40 the identity, q < 0x80 half a turn
 * about x (1, 0, 0, 0), q < 0xE0 four (int8) bytes normalised (all zero: the identity),
 * q < 0xF0 by q & 15: the identity * 1.01, * (1 + 5e-7) (unit to 1e-6), * (1 + 2e-6), zero, a NaN
 * w, an inf x, (0, 0, 0, -1), half a turn about z, (0.6, 0, 0, 0.8), (1e-300, 0, 0, 0), w = -1.01,
 * (0.5, 0.5, 0.5, 0.5), (1, 1, 0, 0), (DBL_MAX, 0, 0, 0), -0 w (zero), (0, 0, 0, 1 + 1e-7);
 * else four value(). */
static void tool_pose(const world *w, reader *r, double pos[3], double q[4])
{
    unsigned b;
    int k;
    for (k = 0; k < 3; k++) {
        b = u8(r);
        pos[k] = b < 0xF0 ? w->centre[k] + ((double)b / 239.0 * 2.0 - 1.0) * 1.5 * w->size
                          : value(r);
    }
    q[0] = q[1] = q[2] = 0.0, q[3] = 1.0;
    b = u8(r);
    if (b < 0x40) return;
    if (b < 0x80) {
        q[0] = 1.0, q[3] = 0.0;
    } else if (b < 0xE0) {
        double n = 0.0;
        for (k = 0; k < 4; k++) q[k] = (double)(int8_t)u8(r), n += q[k] * q[k];
        if (n == 0.0) q[3] = 1.0, n = 1.0;
        for (k = 0; k < 4; k++) q[k] /= sqrt(n);
    } else if (b >= 0xF0) {
        for (k = 0; k < 4; k++) q[k] = value(r);
    } else {
        switch (b & 15u) {
        case 0: q[3] = 1.01; break;
        case 1: q[3] = 1.0 + 5e-7; break;
        case 2: q[3] = 1.0 + 2e-6; break;
        case 3: q[3] = 0.0; break;
        case 4: q[3] = NAN; break;
        case 5: q[0] = INFINITY; break;
        case 6: q[3] = -1.0; break;
        case 7: q[2] = 1.0, q[3] = 0.0; break;
        case 8: q[0] = 0.6, q[3] = 0.8; break;
        case 9: q[0] = 1e-300, q[3] = 0.0; break;
        case 10: q[3] = -1.01; break;
        case 11: q[0] = q[1] = q[2] = q[3] = 0.5; break;
        case 12: q[0] = q[1] = 1.0, q[3] = 0.0; break;
        case 13: q[0] = DBL_MAX, q[3] = 0.0; break;
        case 14: q[3] = -0.0; break;
        default: q[3] = 1.0 + 1e-7; break;
        }
    }
}

/* add_tool: a flags byte f (f & 3 friction: NONE, STICK, NONE, the invalid 2 + (f >> 5);
 * (f >> 2) & 3: 2 a bad struct_size (f & 16: sizeof + 8, else one field short), 3 a NULL def
 * (f & 16: a NULL id instead)), a shape byte s (s % 8, 7: the invalid 7 or, s & 8, -1), the
 * shape's sizes by tool_length(): BOX 3, SPHERE 1, CAPSULE and CYLINDER radius and half_length;
 * HULL a byte h (4 + h % 9 points; (h >> 4) & 3: 2 all at z = 0, 3 the last one's z NaN), a
 * scale, then 3 bytes a point, (int8) b / 128 * scale; SUPPORT a byte k (bit 0 a box, else a
 * sphere; (k >> 1) & 3: 2 NaN along some directions, 3 always NaN; bit 3 a centre of 3 value();
 * bits 4 and 5 both: no support function), then the sphere's radius or the box's 3 half
 * extents; then the pose (tool_pose). */
static void add_tool_call(world *w, reader *r, call *c)
{
    const unsigned f = u8(r), s = u8(r);
    fbf_tool_def *t = &c->tool;
    int k;
    *t = fbf_default_tool_def();
    c->kind = CALL_ADD_TOOL;
    switch (f & 3u) {
    case 1: t->friction = FBF_FRICTION_STICK; break;
    case 3: t->friction = (fbf_friction)(2 + (int)(f >> 5)); break;
    default: t->friction = FBF_FRICTION_NONE;
    }
    if (((f >> 2) & 3u) == 2u)
        t->struct_size = f & 16u ? sizeof *t + 8 : offsetof(fbf_tool_def, friction);
    if (((f >> 2) & 3u) == 3u) c->nulls = f & 16u ? 2u : 1u;
    t->shape = (s & 7u) == 7u ? (fbf_tool_shape)(s & 8u ? -1 : 7) : (fbf_tool_shape)(s & 7u);
    switch (s & 7u) {
    case FBF_TOOL_BOX:
        for (k = 0; k < 3; k++) t->half_extents[k] = tool_length(w, r);
        break;
    case FBF_TOOL_SPHERE: t->radius = tool_length(w, r); break;
    case FBF_TOOL_CAPSULE:
    case FBF_TOOL_CYLINDER:
        t->radius = tool_length(w, r);
        t->half_length = tool_length(w, r);
        break;
    case FBF_TOOL_HULL: {
        const unsigned h = u8(r);
        const double scale = tool_length(w, r);
        t->point_count = 4 + (int)(h % 9u);
        for (k = 0; k < 3 * t->point_count; k++)
            c->points[k] = (double)(int8_t)u8(r) / 128.0 * scale;
        if (((h >> 4) & 3u) == 2u)
            for (k = 0; k < t->point_count; k++) c->points[3 * k + 2] = 0.0;
        if (((h >> 4) & 3u) == 3u) c->points[3 * t->point_count - 1] = NAN;
        t->points = c->points;
        break;
    }
    case FBF_TOOL_SUPPORT: {
        const unsigned b = u8(r);
        static support_shape skipped; /* for an add_tool that will be skipped */
        support_shape *sp = w->tool_adds < MAX_TOOL_ADDS ? &w->supports[w->tool_adds] : &skipped;
        memset(sp, 0, sizeof *sp);
        sp->box = (int)(b & 1u);
        sp->nan = ((b >> 1) & 3u) < 2u ? 0 : (int)((b >> 1) & 3u) - 1;
        if (b & 8u) vec3(r, t->center);
        if (sp->box)
            for (k = 0; k < 3; k++) sp->h[k] = tool_length(w, r);
        else
            sp->r = tool_length(w, r);
        t->support = (b & 48u) == 48u ? NULL : support_of;
        t->support_user = sp;
        break;
    }
    default: break;
    }
    tool_pose(w, r, t->position, t->rotation);
}

/* A tool id: b < 0xF0 a live one (b % their count; b % 4 when there is none); b < 0xF8 by b & 7
 * one of no tool: -1, INT_MIN, INT_MAX, 1 + the largest id so far, 64, the last one removed (-2
 * when none was), -1000, 4 (maybe live); else the first live one (0 when none), and *nulls =
 * (b & 3) or 1 (set_tool_pose: 1 a NULL position, 2 a NULL rotation). */
static int tool_id(const world *w, reader *r, unsigned *nulls)
{
    const unsigned b = u8(r);
    if (b < 0xF0) return live_count ? live_tools[b % (unsigned)live_count] : (int)(b % 4u);
    if (b >= 0xF8) {
        if (nulls) *nulls = (b & 3u) ? (b & 3u) : 1u;
        return live_count ? live_tools[0] : 0;
    }
    switch (b & 7u) {
    case 0: return -1;
    case 1: return INT_MIN;
    case 2: return INT_MAX;
    case 3: return w->tool_slots;
    case 4: return 64;
    case 5: return w->removed_id;
    case 6: return -1000;
    default: return 4;
    }
}

/* ---------------------------------------------------------------------------------------------
 * The calls of 0.8.0 (% 28): fbf_select_vertices on a string of the input, the normals, a body
 * from floats. None of them changes A (checked).
 */

/* 25: a byte L (the string's length L & 63; L >> 6: the positions: A's, A's rest positions,
 * A's with one coordinate NaN (a vertex byte follows), none (the grammar alone)), a byte u
 * (below 0xF0 up_axis u % 3; else by u & 3 the bad up axis -1 or 3, vertex_count 0 or -1),
 * a byte e (bit 7 a message buffer of FBF_ERROR_SIZE, else of e & 15 bytes; bit 6 axes NULL;
 * bit 5 count NULL; bit 4 the positions scaled by a value() that follows), then the string. */
static void select_call(world *w, reader *r)
{
    static double xyz[3 * MAX_VERTICES];
    static snapshot s0, s1;
    const unsigned l = u8(r), source = l >> 6, u = u8(r), e = u8(r);
    const int bad = u >= 0xF0;
    const int up = !bad ? (int)(u % 3u) : (u & 3u) == 0 ? -1 : (u & 3u) == 1 ? 3 : 0;
    const int n = !bad || (u & 3u) < 2 ? w->n : (u & 3u) == 2 ? 0 : -1;
    const size_t msg_size = e & 0x80u ? FBF_ERROR_SIZE : e & 15u;
    int nan_vertex = -1, count = -7, suffix, i, sum = 0;
    unsigned axes = 99u;
    unsigned char *mark;
    char *spec, msg[FBF_ERROR_SIZE];
    fbf_status st, grammar;
    size_t k;
    if (source == 1) FUZZ_CHECK(fbf_body_get_rest_positions(w->a, xyz) == FBF_OK, "rest");
    else FUZZ_CHECK(fbf_body_get_positions(w->a, xyz) == FBF_OK, "positions");
    if (e & 0x10u) { /* scaled by a value() (positions of a host, not of a body: any size) */
        const double scale = value(r);
        for (k = 0; k < 3 * (size_t)w->n; k++) {
            xyz[k] *= scale;
            if (!isfinite(xyz[k])) nan_vertex = (int)(k / 3);
        }
    }
    if (source == 2) {
        nan_vertex = (int)(u8(r) % (unsigned)w->n);
        xyz[3 * nan_vertex + 2] = NAN;
    }
    spec = malloc((l & 63u) + 1); /* exactly: ASan sees a read past the terminator */
    mark = malloc((size_t)w->n);
    FUZZ_CHECK(spec && mark, "out of memory");
    for (k = 0; k < (l & 63u); k++) spec[k] = (char)u8(r);
    spec[k] = '\0';
    memset(mark, 0x55, (size_t)w->n);
    if (tracing())
        fprintf(stderr, "%5d  select(\"%s\", n %d, %s%s, up %d, message %lu%s%s)", w->calls,
                spec, n, source == 3 ? "grammar" : source == 1 ? "rest" : source == 2 ? "NaN" : "now",
                e & 0x10u ? " scaled" : "", up, (unsigned long)msg_size,
                e & 0x40u ? ", axes NULL" : "", e & 0x20u ? ", count NULL" : "");
    take(w->a, w->n, &s0);
    st = select_into(spec, n, source == 3 ? NULL : xyz, up, source == 3 ? NULL : mark,
                     e & 0x20u ? NULL : &count, e & 0x40u ? NULL : &axes, msg_size, msg);
    if (tracing()) fprintf(stderr, " -> %s%s%s\n", fbf_status_string(st), *msg ? ": " : "", msg);
    take(w->a, w->n, &s1);
    FUZZ_CHECK(fuzz_same_bits(&s0, &s1, sizeof s0), "select changed the body");
    grammar = select_into(spec, 0, NULL, 0, NULL, NULL, e & 0x40u ? NULL : &axes, 0, NULL);
    (void)without_suffix(spec, &suffix);
    if (!(e & 0x20u)) FUZZ_CHECK(count == 0 || st == FBF_OK, "a failed select set count %d", count);
    if (st != FBF_OK && msg_size > 1)
        FUZZ_CHECK(msg[0] != '\0', "select('%s') failed (%s) without a message", spec,
                   fbf_status_string(st));
    if (st == FBF_OK) FUZZ_CHECK(msg_size == 0 || msg[0] == '\0', "select('%s') succeeded with "
                                 "the message '%s'", spec, msg);
    if (source == 3) {
        FUZZ_CHECK(st == grammar, "select('%s') of the grammar alone: %s, then %s", spec,
                   fbf_status_string(st), fbf_status_string(grammar));
        for (i = 0; i < w->n; i++) FUZZ_CHECK(mark[i] == 0x55, "the grammar alone wrote a mark");
    } else if (bad) {
        FUZZ_CHECK(st == FBF_E_INVALID_ARGUMENT, "select with up %d, n %d: %s", up, n,
                   fbf_status_string(st));
        for (i = 0; i < w->n; i++) FUZZ_CHECK(mark[i] == 0x55, "a refused select wrote a mark");
    } else if (nan_vertex >= 0) {
        FUZZ_CHECK(st == FBF_E_NOT_FINITE, "select('%s') of positions with a NaN: %s", spec,
                   fbf_status_string(st));
    } else {
        /* the grammar alone refuses what the whole call refuses, but an index out of range */
        if (grammar != FBF_OK) FUZZ_CHECK(st == grammar, "select('%s'): %s, its grammar %s", spec,
                                          fbf_status_string(st), fbf_status_string(grammar));
        else if (st != FBF_OK)
            FUZZ_CHECK(st == FBF_E_INVALID_ARGUMENT && strstr(msg, "out of range") != NULL,
                       "select('%s'): the grammar is OK, the call %s (%s)", spec,
                       fbf_status_string(st), msg);
        if (e & 0x40u) FUZZ_CHECK(!suffix || st == FBF_E_INVALID_ARGUMENT,
                                  "select('%s') took a suffix with axes NULL", spec);
        for (i = 0; i < w->n; i++) {
            FUZZ_CHECK(mark[i] <= 1u, "select('%s'): mark[%d] = %u", spec, i, mark[i]);
            FUZZ_CHECK(st == FBF_OK || mark[i] == 0, "a failed select('%s') marked %d", spec, i);
            sum += mark[i];
        }
        if (st == FBF_OK) {
            if (!(e & 0x20u)) FUZZ_CHECK(count == sum, "select('%s'): count %d, %d marks", spec,
                                         count, sum);
            if (!(e & 0x40u))
                FUZZ_CHECK(axes >= 1u && axes <= 7u && (suffix || axes == FBF_AXIS_ALL),
                           "select('%s'): axes %u", spec, axes);
            check_conjunction(spec, w->n, xyz, up, mark);
        }
        check_selection(spec, w->n, xyz, up); /* again, with every output given */
    }
    free(spec);
    free(mark);
}

/* 26: fbf_body_get_normals and _f of A (and B, the sibling): finite, unit or zero, the floats
 * the doubles rounded, A and B the same bits, A unchanged; NULLs refused. _f allocates: the
 * failing allocation gives FBF_E_NOMEM. */
static void normals_call(world *w)
{
    static double na[3 * MAX_VERTICES], nb[3 * MAX_VERTICES];
    static float fa[3 * MAX_VERTICES];
    static snapshot s0, s1;
    fbf_status st, stf;
    long live;
    int i;
    take(w->a, w->n, &s0);
    if (tracing()) fprintf(stderr, "%5d  normals", w->calls);
    w->alloc->hit = 0;
    live = w->alloc->live;
    st = fbf_body_get_normals(w->a, na);
    stf = fbf_body_get_normals_f(w->a, fa);
    if (tracing()) fprintf(stderr, " -> %s, _f %s\n", fbf_status_string(st),
                           fbf_status_string(stf));
    FUZZ_CHECK(st == FBF_OK, "get_normals: %s", fbf_status_string(st));
    FUZZ_CHECK(stf == FBF_OK || (stf == FBF_E_NOMEM && w->alloc->hit),
               "get_normals_f: %s (failed allocation: %d)", fbf_status_string(stf),
               w->alloc->hit);
    FUZZ_CHECK(w->alloc->live == live, "get_normals_f kept %ld blocks", w->alloc->live - live);
    take(w->a, w->n, &s1);
    FUZZ_CHECK(fuzz_same_bits(&s0, &s1, sizeof s0), "the normals changed the body");
    for (i = 0; i < w->n; i++) {
        const double *v = na + 3 * i;
        const double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        FUZZ_CHECK(isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]),
                   "normal %d is (%g, %g, %g)", i, v[0], v[1], v[2]);
        FUZZ_CHECK((v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0) || fabs(len - 1.0) < 1e-12,
                   "normal %d (%g, %g, %g) has the length %.17g (positions %g %g %g)", i, v[0],
                   v[1], v[2], len, s0.pos[3 * i], s0.pos[3 * i + 1], s0.pos[3 * i + 2]);
    }
    if (stf == FBF_OK)
        for (i = 0; i < 3 * w->n; i++)
            FUZZ_CHECK(fuzz_same_bits(&fa[i], &(float){(float)na[i]}, sizeof(float)),
                       "normals_f[%d] = %.9g, the double %.17g", i, fa[i], na[i]);
    FUZZ_CHECK(fbf_body_get_normals(w->b, nb) == FBF_OK, "B's normals");
    FUZZ_CHECK(fuzz_same_bits(na, nb, 3 * (size_t)w->n * sizeof(double)),
               "A's and B's normals differ");
    FUZZ_CHECK(fbf_body_get_normals(NULL, na) == FBF_E_INVALID_ARGUMENT &&
                   fbf_body_get_normals(w->a, NULL) == FBF_E_INVALID_ARGUMENT &&
                   fbf_body_get_normals_f(NULL, fa) == FBF_E_INVALID_ARGUMENT &&
                   fbf_body_get_normals_f(w->a, NULL) == FBF_E_INVALID_ARGUMENT,
               "a NULL to the normals was not refused");
}

/* 27: fbf_body_create_from_float of A's rest positions and triangles as floats and uint32 in
 * buffers with strides, through A's allocator (its failing allocation too). A byte f: the vertex
 * stride 12 + 4 (f & 7) bytes, the triangle stride 12 + 4 ((f >> 3) & 3); f >> 5: 0-3 nothing
 * wrong, 4 one coordinate (a vertex byte) NaN or inf (a byte), 5 an index (a vertex byte,
 * then a byte: N, N + 7, 2^31, UINT32_MAX), 6 a bad argument (a byte: stride 0, 13, 8, xyz
 * NULL, triangles NULL, xyz misaligned, def->positions set, out NULL), 7 one coordinate
 * (a vertex byte, an axis byte) set to (float) value(). The status must be the double body's
 * (fbf_body_create_ex of the same floats as doubles), or the fault's; a body must equal that
 * one (state hash, rest volume, fiber count, rest positions), and A at create when the floats
 * are A's rest positions exactly. */
static void float_call(world *w, reader *r)
{
    static double rest[3 * MAX_VERTICES], asd[3 * MAX_VERTICES], got[3 * MAX_VERTICES];
    static int tri[3 * MAX_TRIANGLES];
    static uint32_t tbuf[(3 + 3) * MAX_TRIANGLES + 1];
    static float vbuf[(3 + 7) * MAX_VERTICES + 1];
    const unsigned f = u8(r), fault = f >> 5;
    const size_t vs = 12 + 4 * (f & 7u), ts = 12 + 4 * ((f >> 3) & 3u);
    const int nt = fbf_body_triangle_count(w->a);
    fbf_body_def def = w->def;
    fbf_body *fb = NULL, *db = NULL;
    fbf_status want = FBF_OK, st, st_d;
    char err[FBF_ERROR_SIZE], err_d[FBF_ERROR_SIZE];
    const float *xyz = vbuf;
    const uint32_t *tp = tbuf;
    size_t vstride = vs, tstride = ts;
    fbf_body **out;
    int i, k, exact = 1, finite = 1;
    unsigned arg = 0;
    long live = w->alloc->live;
    FUZZ_CHECK(fbf_body_get_rest_positions(w->a, rest) == FBF_OK &&
                   fbf_body_get_triangles(w->a, tri) == FBF_OK, "rest positions, triangles");
    memset(vbuf, 0xff, sizeof vbuf); /* NaN between the vertices: a read of them shows */
    memset(tbuf, 0xff, sizeof tbuf);
    for (i = 0; i < w->n; i++)
        for (k = 0; k < 3; k++) vbuf[i * (vs / 4) + (size_t)k] = (float)rest[3 * i + k];
    for (i = 0; i < nt; i++)
        for (k = 0; k < 3; k++) tbuf[i * (ts / 4) + (size_t)k] = (uint32_t)tri[3 * i + k];
    if (fault == 4 || fault == 7) {
        const int v = (int)(u8(r) % (unsigned)w->n);
        const unsigned b = u8(r);
        vbuf[v * (vs / 4) + b % 3u] = fault == 7 ? (float)value(r) : b & 4u ? INFINITY : NAN;
    } else if (fault == 5) {
        const int t = (int)(u8(r) % (unsigned)nt);
        const unsigned b = u8(r);
        const uint32_t bad[4] = {(uint32_t)w->n, (uint32_t)w->n + 7u, 0x80000000u, 0xffffffffu};
        tbuf[t * (ts / 4) + b % 3u] = bad[(b >> 2) & 3u];
        want = FBF_E_BAD_MESH;
    } else if (fault == 6) {
        arg = u8(r) % 8u;
        want = FBF_E_INVALID_ARGUMENT;
        switch (arg) {
        case 0: vstride = 0; break;
        case 1: vstride = 13; break;
        case 2: tstride = 8; break;
        case 3: xyz = NULL; break;
        case 4: tp = NULL; break;
        case 5: xyz = (const float *)(const void *)((const char *)vbuf + 2); break;
        case 6: def.positions = rest; break;
        default: break; /* out NULL */
        }
    }
    for (i = 0; i < w->n; i++)
        for (k = 0; k < 3; k++) {
            const float x = vbuf[i * (vs / 4) + (size_t)k];
            asd[3 * i + k] = (double)x;
            if (!isfinite(x)) finite = 0;
            if ((double)x != rest[3 * i + k]) exact = 0;
        }
    if (!finite && want == FBF_OK) want = FBF_E_NOT_FINITE;
    out = fault == 6 && arg == 7 ? NULL : &fb;
    if (tracing())
        fprintf(stderr, "%5d  create_from_float(vertex stride %lu, triangle stride %lu, fault %u"
                "/%u, exact %d)", w->calls, (unsigned long)vstride, (unsigned long)tstride, fault,
                arg, exact);
    w->alloc->hit = 0;
    def.positions = fault == 6 && arg == 6 ? rest : NULL;
    def.triangles = NULL;
    def.allocator = w->al;
    def.progress = NULL;
    st = fbf_body_create_from_float(&def, xyz, vstride, tp, tstride, out, err, sizeof err);
    if (tracing()) fprintf(stderr, " -> %s%s%s\n", fbf_status_string(st), *err ? ": " : "", err);
    FUZZ_CHECK(fuzz_known_status(st), "create_from_float: the unknown status %d", (int)st);
    FUZZ_CHECK(st == FBF_OK ? err[0] == '\0' : err[0] != '\0',
               "create_from_float: %s with the message '%s'", fbf_status_string(st), err);
    if (st != FBF_OK) FUZZ_CHECK(fb == NULL, "a failed create_from_float set *out");
    if (w->alloc->hit && st == FBF_E_NOMEM) {
        FUZZ_CHECK(w->alloc->live == live, "a create_from_float without memory kept %ld blocks",
                   w->alloc->live - live);
        return;
    }
    if (want != FBF_OK) {
        FUZZ_CHECK(st == want, "create_from_float with fault %u/%u: %s, not %s (%s)", fault, arg,
                   fbf_status_string(st), fbf_status_string(want), err);
        FUZZ_CHECK(w->alloc->live == live, "a failed create_from_float kept %ld blocks",
                   w->alloc->live - live);
        return;
    }
    def.positions = asd;
    def.triangles = tri;
    def.allocator = NULL;
    st_d = fbf_body_create_ex(&def, &db, err_d, sizeof err_d);
    FUZZ_CHECK(st == st_d, "create_from_float: %s (%s), create_ex of the same values %s (%s)",
               fbf_status_string(st), err, fbf_status_string(st_d), err_d);
    if (st == FBF_OK) {
        const double va = fbf_body_rest_volume(fb), vd = fbf_body_rest_volume(db);
        FUZZ_CHECK(fbf_body_state_hash(fb) == fbf_body_state_hash(db) &&
                       fuzz_same_bits(&va, &vd, sizeof va) &&
                       fbf_body_get_fiber_count(fb) == fbf_body_get_fiber_count(db),
                   "the body from floats differs from the one of the same doubles");
        FUZZ_CHECK(fbf_body_get_rest_positions(fb, got) == FBF_OK &&
                       fuzz_same_bits(got, asd, 3 * (size_t)w->n * sizeof(double)),
                   "the body from floats has other rest positions");
        if (exact)
            FUZZ_CHECK(fbf_body_state_hash(fb) == w->hash0,
                       "the body from A's rest positions as floats differs from A at create");
    }
    fbf_body_destroy(fb);
    fbf_body_destroy(db);
    FUZZ_CHECK(w->alloc->live == live, "create_from_float and destroy kept %ld blocks",
               w->alloc->live - live);
}

static void sequence(world *w, reader *r)
{
    int ops;
    for (ops = 0; ops < MAX_OPS && !at_end(r); ops++) {
        const unsigned op = u8(r) % (w->calls_0_8 ? 28u : w->calls_0_4 ? 25u : 17u);
        call c;
        memset(&c, 0, sizeof c);
        switch (op) {
        case 0:
            c.kind = CALL_FIX;
            c.vertex = vertex(r, w->n);
            c.axes = axes(r);
            run(w, &c);
            break;
        case 1:
            c.kind = CALL_ACCELERATION;
            vec3(r, c.v);
            run(w, &c);
            break;
        case 2:
            c.kind = CALL_FORCE;
            c.vertex = vertex(r, w->n);
            vec3(r, c.v);
            run(w, &c);
            break;
        case 3:
            displacement_call(w, r, &c);
            run(w, &c);
            break;
        case 4:
        case 5: { /* step: b < 0xF8 gives 1 + b % 8, else (int)b - 0xFC (-4 .. 3) */
            const unsigned b = u8(r);
            c.kind = CALL_STEP;
            c.increments = b < 0xF8 ? 1 + (int)(b % 8u) : (int)b - 0xFC;
            if (c.increments > w->increments_left) break;
            if (c.increments > 0) w->increments_left -= c.increments;
            run(w, &c);
            break;
        }
        case 6:
            c.kind = CALL_RESET;
            run(w, &c);
            break;
        case 7:
            read_outs(w);
            if (tracing())
                fprintf(stderr, "     read-outs: P = %g, volume = %g\n", fbf_body_pressure(w->a),
                        fbf_body_volume(w->a));
            break;
        case 8: support(w, r); break;
        case 9: { /* NULL vectors */
            const unsigned b = u8(r) % 3u;
            c.kind = b == 0 ? CALL_NULL_ACCELERATION : b == 1 ? CALL_NULL_FORCE
                                                              : CALL_NULL_DISPLACEMENT;
            c.vertex = vertex(r, w->n);
            run(w, &c);
            break;
        }
        case 10: { /* b < 0x80: A's allocation count + 1 + b % 32 fails; else A's progress
                      callback cancels at its call count + 1 + b % 16 */
            const unsigned b = u8(r);
            if (b < 0x80) {
                w->alloc->fail_at = w->alloc->count + 1 + (long)(b % 32u);
                w->alloc->hit = 0;
                if (tracing())
                    fprintf(stderr, "     allocation %ld will fail\n", w->alloc->fail_at);
            } else {
                w->progress->cancel_at = w->progress->calls + 1 + (long)(b % 16u);
                w->progress->hit = 0;
                if (tracing())
                    fprintf(stderr, "     progress call %ld will cancel\n", w->progress->cancel_at);
            }
            break;
        }
        case 11: /* a gravity-like acceleration: (0, 0, -positive()) */
            c.kind = CALL_ACCELERATION;
            c.v[2] = -positive(r);
            run(w, &c);
            break;
        case 12:
            c.kind = CALL_VOLUME;
            c.v[0] = target_volume(w, r);
            run(w, &c);
            break;
        case 13: /* add_tool: skipped beyond MAX_TOOLS alive or MAX_TOOL_ADDS made */
            add_tool_call(w, r, &c);
            if (live_count >= MAX_TOOLS || w->tool_adds >= MAX_TOOL_ADDS) break;
            w->tool_adds++;
            run(w, &c);
            break;
        case 14:
            c.kind = CALL_TOOL_POSE;
            c.tool_id = tool_id(w, r, &c.nulls);
            tool_pose(w, r, c.tool.position, c.tool.rotation);
            run(w, &c);
            break;
        case 15:
            c.kind = CALL_REMOVE_TOOL;
            c.tool_id = tool_id(w, r, NULL);
            run(w, &c);
            break;
        case 16:
            tool_read_outs(w);
            break;
        case 17:
            c.kind = CALL_REFACTOR;
            run(w, &c);
            break;
        case 18:
            young_call(w, r, &c);
            run(w, &c);
            break;
        case 19:
        case 20:
            constant_call(w, r, &c, op == 19 ? CALL_SURFACE_TENSION : CALL_DENSITY);
            run(w, &c);
            break;
        case 21:
        case 23:
            batch_call(w, r, &c, op == 21 ? CALL_FORCES : CALL_FIX_MANY);
            run(w, &c);
            break;
        case 22: /* clear_forces: a byte, bit 0: the twin gets a zero set_force per vertex */
            c.kind = CALL_CLEAR_FORCES;
            c.singles = (int)(u8(r) & 1u);
            run(w, &c);
            break;
        case 25: select_call(w, r); break;
        case 26: normals_call(w); break;
        case 27: float_call(w, r); break;
        default: { /* 24 clone: a byte b, from 0xF0 a NULL copy; else b & 1: keep A's original */
            const unsigned b = u8(r);
            c.kind = CALL_CLONE;
            if (b >= 0xF0) c.nulls = 1u;
            else c.keep = (int)(b & 1u);
            run(w, &c);
            break;
        }
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static fuzz_alloc alloc; /* must outlive body A */
    static fbf_allocator al;
    static progress_state prog;
    reader r;
    fbf_mesh m;
    fbf_body_def def = fbf_default_body_def();
    world w;
    char err[256], err_b[256];
    double mesh_size;
    long fail_at;
    int fields_0_4;
    fbf_status st, st_b;
    r.data = data;
    r.size = size;
    r.pos = 0;
    memset(&alloc, 0, sizeof alloc);
    memset(&prog, 0, sizeof prog);
    al = fuzz_allocator(&alloc);
    memset(&m, 0x5a, sizeof m);
    if (make_mesh(&r, &m, &mesh_size) != FBF_OK) return 0;
    make_def(&r, &def, mesh_size, m.vertex_count, &fail_at, &fields_0_4);
    def.vertex_count = m.vertex_count;
    def.positions = m.positions;
    def.triangle_count = m.triangle_count;
    def.triangles = m.triangles;

    memset(&w, 0, sizeof w);
    w.n = m.vertex_count;
    w.size = mesh_size;
    w.removed_id = -2;
    live_count = 0;
    {
        double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
        int i, k;
        for (i = 0; i < m.vertex_count; i++)
            for (k = 0; k < 3; k++) {
                lo[k] = fmin(lo[k], m.positions[3 * i + k]);
                hi[k] = fmax(hi[k], m.positions[3 * i + k]);
            }
        for (k = 0; k < 3; k++) w.centre[k] = 0.5 * (lo[k] + hi[k]);
    }
    w.alloc = &alloc;
    w.al = &al;
    w.progress = &prog;
    /* the library's default when the def's struct_size leaves the field out */
    w.max_increments = def.struct_size >= offsetof(fbf_body_def, max_increments) + sizeof(int)
                           ? def.max_increments
                           : fbf_default_body_def().max_increments;
    w.increments_left = MAX_INCREMENTS;
    w.sparse_lu = def.solver == FBF_SOLVER_SPARSE_LU;
    {
        const fbf_body_def d = fbf_default_body_def();
        const int has_mode = def.struct_size >= offsetof(fbf_body_def, mode) + sizeof def.mode;
        const int has_0_3 = def.struct_size >= offsetof(fbf_body_def, max_increment_displacement)
                                                   + sizeof(double);
        w.linear = (has_mode ? def.mode : d.mode) == FBF_MODE_LINEAR;
        w.volume_exact = (has_0_3 ? def.volume : d.volume) == FBF_VOLUME_EXACT;
        w.adaptive = (has_0_3 ? def.tolerance : d.tolerance) > 0.0;
        prog.adaptive = w.adaptive;
        { /* 0.4.0: the calls of 0.4.0, and what the library takes of the def */
#define HAS(field) (def.struct_size >= offsetof(fbf_body_def, field) + sizeof def.field)
            const fbf_solver solver = HAS(solver) ? def.solver : d.solver;
            const double cutoff = HAS(fiber_cutoff) ? def.fiber_cutoff : d.fiber_cutoff;
            const int cull = HAS(cull_concave) ? def.cull_concave : d.cull_concave;
            w.eliminate = (HAS(bc) ? def.bc : d.bc) == FBF_BC_ELIMINATE;
            w.calls_0_4 = fields_0_4 != 0;
            w.calls_0_8 = fields_0_4 == 2;
            memcpy(w.young, HAS(young) ? def.young : d.young, sizeof w.young);
            w.gamma = HAS(surface_tension) ? def.surface_tension : d.surface_tension;
            w.density = HAS(density) ? def.density : d.density;
            w.refactor_iterations =
                HAS(refactor_iterations) ? def.refactor_iterations : d.refactor_iterations;
            w.column_cache_bytes =
                HAS(column_cache_bytes) ? def.column_cache_bytes : d.column_cache_bytes;
            w.whole_system = solver == FBF_SOLVER_DENSE_LU || solver == FBF_SOLVER_SPARSE_LU;
            /* AUTO: SPARSE when fibers are left out and the build has it (fbf_solver) */
            w.block = solver == FBF_SOLVER_BLOCK ||
                      (solver == FBF_SOLVER_AUTO &&
                       (!(cutoff > 0.0 || cull) || !fbf_solver_available(FBF_SOLVER_SPARSE)));
#undef HAS
        }
    }
    def.allocator = NULL;
    st_b = fbf_body_create_ex(&def, &w.b, err_b, sizeof err_b);
    def.allocator = &al;
    def.progress = progress; /* A only: it never changes a result */
    def.progress_user = &prog;
    alloc.fail_at = fail_at;
    st = fbf_body_create_ex(&def, &w.a, err, sizeof err);
    if (tracing())
        fprintf(stderr, "create: %d vertices, young %g %g %g, gamma %g, density %g, mode %d, "
                "solver %d, bc %d, cutoff %g, cull %d/%d, stiffness %g, law %s, "
                "max_increments %d, volume %d, stepping %d, tolerance %g, "
                "max_increment_displacement %g, refactor_iterations %d, column_cache_bytes %lu, "
                "calls of 0.4.0 %d, of 0.8.0 %d, struct_size %lu, failing allocation %ld -> %s%s%s\n", w.n,
                def.young[0], def.young[1], def.young[2], def.surface_tension, def.density,
                (int)def.mode, (int)def.solver, (int)def.bc, def.fiber_cutoff, def.cull_concave,
                def.recull_each_step, def.fixed_stiffness,
                def.young_law ? "exponential" : "none", def.max_increments, (int)def.volume,
                (int)def.stepping, def.tolerance, def.max_increment_displacement,
                def.refactor_iterations, (unsigned long)def.column_cache_bytes, w.calls_0_4, w.calls_0_8,
                (unsigned long)def.struct_size, fail_at, fbf_status_string(st), st ? ": " : "",
                err);
    FUZZ_CHECK(fuzz_known_status(st), "create returned the unknown status %d", (int)st);
    if (alloc.hit && st != FBF_OK)
        FUZZ_CHECK(st == FBF_E_NOMEM, "create met a failed allocation but returned %s (%s)",
                   fbf_status_string(st), err);
    if (st != FBF_OK) {
        FUZZ_CHECK(w.a == NULL, "a failed create left *out set");
        FUZZ_CHECK(err[0] != '\0', "create failed (%s) without a message", fbf_status_string(st));
        FUZZ_CHECK(alloc.live == 0, "a failed create (%s) leaked %ld blocks",
                   fbf_status_string(st), alloc.live);
        if (!alloc.hit)
            FUZZ_CHECK(st_b == st, "create: %s with the counting allocator, %s with malloc",
                       fbf_status_string(st), fbf_status_string(st_b));
        fbf_body_destroy(w.b);
        fbf_mesh_free(&m);
        return 0;
    }
    FUZZ_CHECK(st_b == FBF_OK, "create: OK with the counting allocator, %s (%s) with malloc",
               fbf_status_string(st_b), err_b);
    FUZZ_CHECK(err[0] == '\0', "a successful create left the message '%s'", err);
    alloc.fail_at = 0;
    fbf_mesh_free(&m); /* the def's arrays are copied at create */
    {
        static snapshot s, twin;
        char where[160];
        take(w.a, w.n, &s);
        check_finite(&s, w.n, "create");
        take(w.b, w.n, &twin);
        FUZZ_CHECK(difference(&s, &twin, w.n, where, sizeof where)[0] == '\0',
                   "the two bodies differ after create: %s", where);
        w.rest_volume = w.target_volume = w.applied_volume = fbf_body_rest_volume(w.a);
        FUZZ_CHECK(fuzz_same_bits(&w.rest_volume, &s.volume, sizeof(double)),
                   "create: rest volume %.17g, volume %.17g", w.rest_volume, s.volume);
        FUZZ_CHECK(isfinite(w.rest_volume) && w.rest_volume > 0.0, "create: rest volume %g",
                   w.rest_volume);
        {
            const double rest_b = fbf_body_rest_volume(w.b);
            fbf_step_stats sb;
            FUZZ_CHECK(fuzz_same_bits(&w.rest_volume, &rest_b, sizeof(double)),
                       "create: rest volume %.17g, twin %.17g", w.rest_volume, rest_b);
            stats_of(w.a, &w.stats);
            stats_of(w.b, &sb);
            FUZZ_CHECK(fuzz_all_zero(&w.stats, sizeof w.stats) && fuzz_all_zero(&sb, sizeof sb),
                       "create: the step stats are not zero");
        }
    }
    check_fixed(&w, w.a, "A");
    w.def = def;
    w.def.positions = NULL, w.def.triangles = NULL; /* freed with the mesh */
    w.hash0 = fbf_body_state_hash(w.a);
    sequence(&w, &r);
    fbf_body_destroy(w.a);
    fbf_body_destroy(w.b);
    fbf_body_destroy(w.sibling);
    FUZZ_CHECK(alloc.live == 0, "fbf_body_destroy left %ld blocks of its allocator", alloc.live);
    return 0;
}
