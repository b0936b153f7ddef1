/* Grabs (fiberfluid.h, "Grabs"; README "Grabbing a patch"): a patch of the surface held and
 * moved as a simulator's grasper or mouse holds tissue, as a thin layer over the fixes and
 * prescribed displacements. A grab fixes every axis of the vertices within its radius
 * (fbf__body_fix_vertices: their reactions restart, and in linear mode the next step holds them
 * as rows on the factor in hand, src/constraints.c), prescribes each its displacement at the
 * grab plus its weight times the grab's displacement (shift.target), reads its force from the
 * reactions (src/reactions.c) and frees them at the release, their supports' forces turned into
 * applied forces that the next step releases. Its bookkeeping is state (src/state.h: the slots,
 * each vertex's slot, the next vertex of its slot, weight and base), so that a copy takes it,
 * the hash reads it and a reset holds the patch at rest; the sums of the patch's stiffness rows
 * are work (b->grab_rows), kept by the factor's generation. */
#include "body.h"

#include "common.h"
#include "reactions.h"

#include <math.h>
#include <string.h>

enum { FIRST_SLOTS = 4 };

/* ---------------------------------------------------------------------------------------------
 * The arrays: the state's per-vertex ones on the first grab, the slots (state and work) grown
 * as tools' are.
 */

static void free_vertex_arrays(fbf_body *b)
{
    fbf__state *s = &b->now;
    fbf__free(&b->allocator, s->grab_of), s->grab_of = NULL;
    fbf__free(&b->allocator, s->grab_next), s->grab_next = NULL;
    fbf__free(&b->allocator, s->grab_weight), s->grab_weight = NULL;
    fbf__free(&b->allocator, s->grab_base), s->grab_base = NULL;
}

static fbf_status vertex_arrays(fbf_body *b)
{
    const size_t N = (size_t)b->N;
    fbf__state *s = &b->now;
    if (s->grab_of) return FBF_OK;
    s->grab_of = fbf__calloc(&b->allocator, N, sizeof(int));
    s->grab_next = fbf__calloc(&b->allocator, N, sizeof(int));
    s->grab_weight = fbf__calloc(&b->allocator, N, sizeof(double));
    s->grab_base = fbf__calloc(&b->allocator, 3 * N, sizeof(double));
    if (!s->grab_of || !s->grab_next || !s->grab_weight || !s->grab_base) {
        free_vertex_arrays(b);
        return FBF_E_NOMEM;
    }
    memset(s->grab_of, 0xff, N * sizeof(int)); /* -1: no grab */
    memset(s->grab_next, 0xff, N * sizeof(int));
    return FBF_OK;
}

static void free_slot_rows(fbf_body *b, int slot)
{
    int d;
    for (d = 0; d < 3; d++) {
        fbf__free(&b->allocator, b->grab_rows[slot].sum[d]);
        b->grab_rows[slot].sum[d] = NULL;
    }
    b->grab_rows[slot].generation = 0;
}

/* The sums of a slot's rows, made at its grab (linear mode reads them). */
static fbf_status slot_rows(fbf_body *b, int slot)
{
    int d;
    if (b->mode != FBF_MODE_LINEAR) return FBF_OK;
    for (d = 0; d < 3; d++)
        if (!(b->grab_rows[slot].sum[d] = fbf__calloc(&b->allocator, 3 * (size_t)b->N + 1,
                                                      sizeof(double)))) {
            free_slot_rows(b, slot);
            return FBF_E_NOMEM;
        }
    b->grab_rows[slot].generation = 0;
    return FBF_OK;
}

/* Room for cap slots in the state's slots and in their work. */
static fbf_status grow_slots(fbf_body *b, int cap)
{
    fbf__grab *slots = fbf__calloc(&b->allocator, (size_t)cap, sizeof *slots);
    fbf__grab_rows *rows = fbf__calloc(&b->allocator, (size_t)cap, sizeof *rows);
    if (!slots || !rows) {
        fbf__free(&b->allocator, slots);
        fbf__free(&b->allocator, rows);
        return FBF_E_NOMEM;
    }
    if (b->now.grab) memcpy(slots, b->now.grab, (size_t)b->now.grab_slots * sizeof *slots);
    if (b->grab_rows) memcpy(rows, b->grab_rows, (size_t)b->now.grab_slots * sizeof *rows);
    fbf__free(&b->allocator, b->now.grab);
    fbf__free(&b->allocator, b->grab_rows);
    b->now.grab = slots;
    b->grab_rows = rows;
    b->now.grab_capacity = cap;
    return FBF_OK;
}

/* A free slot (growing the arrays; a new one is counted in grab_slots), or -1 out of memory. */
static int free_slot(fbf_body *b)
{
    int s;
    for (s = 0; s < b->now.grab_slots; s++)
        if (b->now.grab[s].count == 0) return s;
    if (b->now.grab_slots == b->now.grab_capacity &&
        grow_slots(b, b->now.grab_capacity ? 2 * b->now.grab_capacity : FIRST_SLOTS) != FBF_OK)
        return -1;
    b->now.grab[b->now.grab_slots].first = -1;
    return b->now.grab_slots++;
}

void fbf__body_free_grabs(fbf_body *b)
{
    int s;
    for (s = 0; b->grab_rows && s < b->now.grab_slots; s++) free_slot_rows(b, s);
    fbf__free(&b->allocator, b->grab_rows);
    b->grab_rows = NULL; /* the state's arrays go with the state (fbf__state_free) */
}

fbf_status fbf__body_copy_grabs(fbf_body *to, const fbf_body *from)
{
    fbf_status st;
    int s;
    if (!from->now.grab_of) return FBF_OK;
    if ((st = vertex_arrays(to)) != FBF_OK ||
        (from->now.grab_capacity > 0 && (st = grow_slots(to, from->now.grab_capacity)) != FBF_OK))
        return st; /* what was made goes with the copy, which its caller destroys */
    to->now.grab_slots = from->now.grab_slots; /* fbf__state_copy fills them */
    for (s = 0; s < from->now.grab_slots; s++)
        if (from->now.grab[s].count > 0 && (st = slot_rows(to, s)) != FBF_OK) return st;
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * The calls.
 */

/* The grab slot `id` holds a grab, else FBF_E_INVALID_ARGUMENT with a message naming call. */
static fbf_status check_id(fbf_body *b, int id, const char *call)
{
    if (b->now.grab && id >= 0 && id < b->now.grab_slots && b->now.grab[id].count > 0)
        return FBF_OK;
    return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "%s: grab %d does not exist (ids come from "
                          "fbf_body_grab and end at fbf_body_release_grab)", call, id);
}

/* The weight of a vertex at distance r < radius from the grab point. */
static double weight(fbf_grab_falloff falloff, double r, double radius)
{
    const double q = r / radius, s = 1.0 - q * q;
    return falloff == FBF_GRAB_RIGID ? 1.0 : s * s;
}

static double distance_to(const fbf_body *b, int v, const double point[3])
{
    const double dx = b->p.X[v + 1] - point[0], dy = b->p.Y[v + 1] - point[1],
                 dz = b->p.Z[v + 1] - point[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* A vertex the host fixes on some axis (a tools' pin is no fix), or another grab holds: a
 * grab leaves it as it is. */
static int held_already(const fbf_body *b, int v)
{
    int d;
    for (d = 0; d < 3; d++)
        if (b->p.Fixed[v + 1 + d * b->N] == 1) return 1;
    return b->now.grab_of && b->now.grab_of[v] >= 0;
}

/* The vertices a grab at point of radius takes, into b->loaded[0..count-1] (scratch between
 * steps), ascending; FBF_E_INVALID_ARGUMENT with a message when there is none. */
static fbf_status patch(fbf_body *b, const double point[3], double radius, int *count)
{
    double nearest = HUGE_VAL;
    int v, taken = 0, skipped = 0, closest = 0;
    for (v = 0; v < b->N; v++) {
        const double r = distance_to(b, v, point);
        if (r < nearest) nearest = r, closest = v;
        if (!(r < radius)) continue;
        if (held_already(b, v)) skipped++;
        else b->loaded[taken++] = v;
    }
    *count = taken;
    if (taken > 0) return FBF_OK;
    if (skipped > 0)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "grab: the %d vertices within radius "
                              "%g of (%g, %g, %g) are all fixed or held by another grab", skipped,
                              radius, point[0], point[1], point[2]);
    return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "grab: no vertex within radius %g of (%g, "
                          "%g, %g); the nearest, vertex %d, is %g away", radius, point[0],
                          point[1], point[2], closest, nearest);
}

static fbf_status check_grab(fbf_body *b, const double point[3], double radius,
                             fbf_grab_falloff falloff, const int *id)
{
    int k;
    if (!point || !id)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "grab: %s is NULL",
                              point ? "id" : "point");
    if ((k = fbf__non_finite_component(point)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "grab: point %c = %g is not finite",
                              "xyz"[k], point[k]);
    if (!fbf__is_finite(radius))
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "grab: radius = %g is not finite", radius);
    if (!(radius > 0.0))
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "grab: radius = %g: must be > 0",
                              radius);
    if (falloff != FBF_GRAB_SMOOTH && falloff != FBF_GRAB_RIGID)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "grab: falloff %d is not an "
                              "fbf_grab_falloff", (int)falloff);
    return FBF_OK;
}

/* Slot s takes the fixed vertices b->loaded[0..count-1]: weights, bases (where each is now:
 * the fix set its prescribed displacement to it), the list in ascending order. */
static void fill_slot(fbf_body *b, int s, const double point[3], double radius,
                      fbf_grab_falloff falloff, int count)
{
    fbf__state *st = &b->now;
    fbf__grab *g = &st->grab[s];
    int k;
    memcpy(g->point, point, sizeof g->point);
    g->radius = radius;
    g->first = b->loaded[0];
    g->count = count;
    for (k = 0; k < count; k++) {
        const int v = b->loaded[k];
        st->grab_of[v] = s;
        st->grab_next[v] = k + 1 < count ? b->loaded[k + 1] : -1;
        st->grab_weight[v] = weight(falloff, distance_to(b, v, point), radius);
        memcpy(st->grab_base + 3 * v, st->shift.target + 3 * v, 3 * sizeof(double));
    }
}

fbf_status fbf_body_grab_ex(fbf_body *b, const double point[3], double radius,
                            fbf_grab_falloff falloff, int *id)
{
    const int first = b && !b->now.grab_of, slots = b ? b->now.grab_slots : 0;
    fbf_status st;
    int slot, count;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_grab");
    if ((st = check_grab(b, point, radius, falloff, id)) != FBF_OK ||
        (st = patch(b, point, radius, &count)) != FBF_OK)
        return st;
    slot = -1;
    if ((st = vertex_arrays(b)) == FBF_OK && (slot = free_slot(b)) < 0) st = FBF_E_NOMEM;
    if (st == FBF_OK && (st = slot_rows(b, slot)) == FBF_OK)
        st = fbf__body_fix_vertices(b, count, b->loaded, FBF_AXIS_ALL, 0, 1); /* its message */
    if (st != FBF_OK) {
        if (slot >= 0) free_slot_rows(b, slot);
        b->now.grab_slots = slots; /* a slot added for it goes (the room stays) */
        if (first) free_vertex_arrays(b); /* a body that never grabbed has none */
        return st == FBF_E_NOMEM ? fbf__body_fail(b, st, "grab: out of memory") : st;
    }
    fill_slot(b, slot, point, radius, falloff, count);
    *id = slot;
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_grab(fbf_body *b, const double point[3], double radius, int *id)
{
    return fbf_body_grab_ex(b, point, radius, FBF_GRAB_SMOOTH, id);
}

fbf_status fbf_body_move_grab(fbf_body *b, int id, const double displacement[3])
{
    const double *d = displacement;
    fbf__state *s;
    int v, k;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_move_grab");
    if (check_id(b, id, "move_grab") != FBF_OK) return FBF_E_INVALID_ARGUMENT;
    if (!d) return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "move_grab: displacement is NULL");
    if ((k = fbf__non_finite_component(d)) >= 0)
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "move_grab: displacement %c = %g is not "
                              "finite", "xyz"[k], d[k]);
    s = &b->now;
    for (v = s->grab[id].first; v >= 0; v = s->grab_next[v]) /* first all, then store */
        for (k = 0; k < 3; k++)
            if (!fbf__is_finite(s->grab_base[3 * v + k] + s->grab_weight[v] * d[k]))
                return fbf__body_fail(b, FBF_E_NOT_FINITE, "move_grab: vertex %d's "
                                      "prescribed %c is not finite", v, "xyz"[k]);
    for (v = s->grab[id].first; v >= 0; v = s->grab_next[v])
        for (k = 0; k < 3; k++) {
            const double target = s->grab_base[3 * v + k] + s->grab_weight[v] * d[k];
            s->shift.target[3 * v + k] = target;
            if (target != 0.0) s->shifts_set = 1;
        }
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_release_grab(fbf_body *b, int id)
{
    fbf__state *s;
    fbf__grab *g;
    int v, next, k, count = 0;
    fbf_status st;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_release_grab");
    if (check_id(b, id, "release_grab") != FBF_OK) return FBF_E_INVALID_ARGUMENT;
    s = &b->now;
    g = &s->grab[id];
    for (v = g->first; v >= 0; v = s->grab_next[v]) b->loaded[count++] = v;
    /* frees them, each freed axis keeping what it carries now in its reaction (a failure
     * changes nothing) ... */
    if ((st = fbf__body_fix_vertices(b, count, b->loaded, 0, 0, 1)) != FBF_OK) return st;
    /* ... which becomes an applied force the next step takes back to the host's target: the
     * support's force on the vertex, minus its reaction */
    for (v = g->first; v >= 0; v = next) {
        next = s->grab_next[v];
        for (k = 0; k < 3; k++) {
            s->force.applied[3 * v + k] -= s->reaction[3 * v + k];
            s->reaction[3 * v + k] = 0.0;
            s->grab_base[3 * v + k] = 0.0;
        }
        s->grab_of[v] = s->grab_next[v] = -1;
        s->grab_weight[v] = 0.0;
    }
    s->forces_set = 1;
    b->force_pending = FBF__FORCES_ANY; /* the freed vertices' applied forces moved */
    memset(g, 0, sizeof *g);
    g->first = -1;
    free_slot_rows(b, id);
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_get_grab_force(const fbf_body *cb, int id, double force[3])
{
    fbf_body *b = (fbf_body *)(void *)cb; /* the rows' sums are work, kept by generation */
    fbf__grab_rows *rows;
    fbf_status st;
    int k;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__REFUSE_IF_BUSY(b, "fbf_body_get_grab_force"); /* linear mode: the step's scratch */
    if (check_id(b, id, "get_grab_force") != FBF_OK) return FBF_E_INVALID_ARGUMENT;
    if (!force) return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "get_grab_force: force is NULL");
    rows = &b->grab_rows[id];
    if (rows->force_of == b->readouts.version + 1) { /* read since the last change */
        memcpy(force, rows->force, sizeof rows->force);
        return FBF_OK;
    }
    if (fbf__reactions_need_rows(fbf__body_ctx(b)) && rows->generation != b->sys.generation) {
        if ((st = fbf__reactions_sum_rows(fbf__body_ctx(b), b->now.grab[id].first,
                                          b->now.grab_next, rows->sum)) != FBF_OK)
            return fbf__body_fail(b, st, "get_grab_force: %s", fbf_status_string(st));
        rows->generation = b->sys.generation;
    }
    fbf__reactions_sum(fbf__body_ctx(b), b->now.grab[id].first, b->now.grab_next, rows->sum,
                       force);
    for (k = 0; k < 3; k++) force[k] = -force[k]; /* the grab's on the body */
    memcpy(rows->force, force, sizeof rows->force);
    rows->force_of = b->readouts.version + 1;
    return FBF_OK;
}

fbf_status fbf_body_get_grab_vertices(const fbf_body *cb, int id, int capacity, int *vertices,
                                      double *weights, int *count)
{
    fbf_body *b = (fbf_body *)(void *)cb; /* for the message */
    const fbf__state *s;
    int v, k = 0;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    if (check_id(b, id, "get_grab_vertices") != FBF_OK) return FBF_E_INVALID_ARGUMENT;
    if (!count || capacity < 0)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "get_grab_vertices: %s",
                              count ? "capacity < 0" : "count is NULL");
    s = &b->now;
    for (v = s->grab[id].first; v >= 0; v = s->grab_next[v], k++) {
        if (k >= capacity) continue;
        if (vertices) vertices[k] = v;
        if (weights) weights[k] = s->grab_weight[v];
    }
    *count = k;
    return FBF_OK;
}
