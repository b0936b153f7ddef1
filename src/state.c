/* The state's field table (state.h): save, restore, copy, hash, reset and free walk it. */
#include "state.h"

#include "common.h"
#include "cull.h"

#include <string.h>

/* How long a field is. */
typedef enum length {
    INLINE,    /* the field itself: `size` bytes inside the struct */
    AXES,      /* `arrays` pointers to [1..N] doubles (index 0 unused, not copied) */
    PER_AXIS3, /* a pointer to 3N doubles, 0-based */
    PER_VERTEX, /* a pointer to N ints, 0-based */
    PER_VERTEX_DOUBLE, /* a pointer to N doubles, 0-based */
    KEPT_BITS, /* a pointer to the kept-fiber bitset */
    PER_FACE_EDGE, /* a pointer to 3 F signed chars */
    TOOL_SLOTS, /* a pointer to tool_slots fbf__tool_state (room for tool_capacity) */
    GRAB_SLOTS  /* a pointer to grab_slots fbf__grab (room for grab_capacity) */
} length;

enum {
    STEP = 1,     /* a step may change it: saved at a step's start, restored on failure */
    COPY = 2,     /* a copy of the body takes it (fbf_body_clone) */
    HASH = 4,     /* fbf_body_state_hash reads it */
    RESET = 8,    /* fbf_body_reset zeroes it */
    NO_TOOL = 16, /* RESET fills it with -1 (no tool) instead */
    BORROWED = 32 /* the live state points to another's array: it does not free it */
};

typedef struct field {
    const char *name;
    size_t offset; /* in fbf__state */
    length length;
    size_t size;   /* INLINE: bytes */
    int arrays;    /* AXES: how many pointers */
    unsigned flags;
    /* NULL, or whether a step can change it in this state (a step need not save what it
     * leaves: loads never set stay 0, and linear mode's steps leave the reactions alone). */
    int (*step_changes)(const fbf__state *s);
} field;

static int forces_set(const fbf__state *s) { return s->forces_set; }
static int shifts_set(const fbf__state *s) { return s->shifts_set; }
static int nonlinear(const fbf__state *s) { return s->nonlinear; }
static int reculls(const fbf__state *s) { return s->recull; }

#define AT(member) #member, offsetof(fbf__state, member)
#define SCALAR(member) AT(member), INLINE, sizeof(((fbf__state *)0)->member), 0

/* The state, field by field. The hash reads the HASH fields in this order. Adding a field to
 * the state is adding it to the struct and one line here. */
static const field fields[] = {
    {AT(shape), AXES, 0, 3, STEP | COPY | HASH | BORROWED, NULL},
    {SCALAR(pressure), STEP | COPY | HASH | RESET, NULL},
    {SCALAR(volume.applied), STEP | COPY | HASH, NULL},
    {SCALAR(accel.applied), STEP | COPY | HASH | RESET, NULL},
    {AT(force.applied), PER_AXIS3, 0, 0, STEP | COPY | HASH | RESET, forces_set},
    {AT(shift.applied), PER_AXIS3, 0, 0, STEP | COPY | HASH | RESET, shifts_set},
    {AT(force.target), PER_AXIS3, 0, 0, COPY | RESET, NULL},
    {AT(shift.target), PER_AXIS3, 0, 0, COPY | RESET, NULL},
    {SCALAR(forces_set), COPY, NULL},
    {SCALAR(shifts_set), COPY, NULL},
    {SCALAR(accel.target), COPY | RESET, NULL},
    {SCALAR(density), STEP | COPY, NULL},
    {SCALAR(volume.target), COPY, NULL},
    {AT(contact_force), PER_AXIS3, 0, 0, STEP | COPY | RESET, NULL},
    {AT(contact_tool), PER_VERTEX, 0, 0, STEP | COPY | RESET | NO_TOOL, NULL},
    {AT(stick_point), PER_AXIS3, 0, 0, STEP | COPY, NULL},
    {AT(stick_tool), PER_VERTEX, 0, 0, STEP | COPY | RESET | NO_TOOL, NULL},
    {AT(tool), TOOL_SLOTS, 0, 0, STEP, NULL},
    {AT(reaction), PER_AXIS3, 0, 0, STEP | COPY | RESET, nonlinear},
    {AT(reaction_loads), PER_AXIS3, 0, 0, STEP | COPY | RESET, NULL},
    {AT(reaction_base), PER_AXIS3, 0, 0, COPY | RESET, NULL},
    {SCALAR(reaction_base_pressure), COPY | RESET, NULL},
    {SCALAR(reaction_moved), STEP | COPY | RESET, NULL},
    {AT(guess), AXES, 0, FBF__GUESSES, STEP | BORROWED, nonlinear},
    {SCALAR(guess_valid), STEP, nonlinear},
    {SCALAR(guess_SZ), STEP, nonlinear},
    {AT(kept), KEPT_BITS, 0, 0, STEP | COPY | BORROWED, reculls},
    {SCALAR(kept_pairs), STEP | COPY, reculls},
    {SCALAR(stats), COPY, NULL},
    /* the fold test's windings (step_checks.h): how the shape came about, not what it is, so
     * not hashed (0.5.0's hash of a shape stays its hash) */
    {AT(winding), PER_FACE_EDGE, 0, 0, STEP | COPY | RESET, NULL},
    /* grabs: boundary conditions the host sets, which a step leaves alone; reset holds their
     * vertices at rest (the bases go to 0 with the prescribed displacements) */
    {AT(grab), GRAB_SLOTS, 0, 0, COPY | HASH, NULL},
    {AT(grab_of), PER_VERTEX, 0, 0, COPY | HASH, NULL},
    {AT(grab_next), PER_VERTEX, 0, 0, COPY | HASH, NULL},
    {AT(grab_weight), PER_VERTEX_DOUBLE, 0, 0, COPY | HASH, NULL},
    {AT(grab_base), PER_AXIS3, 0, 0, COPY | HASH | RESET, NULL},
};
enum { FIELDS = sizeof fields / sizeof fields[0] };

static void *at(const fbf__state *s, const field *f) { return (char *)s + f->offset; }

/* The pointer a field of length other than INLINE and AXES holds. */
static void **pointer(const fbf__state *s, const field *f) { return (void **)at(s, f); }

/* The bytes of one array of f in s. */
static size_t array_bytes(const fbf__state *s, const field *f, int capacity)
{
    const size_t N = (size_t)s->N;
    switch (f->length) {
    case INLINE: return f->size;
    case AXES: return N * sizeof(double); /* from index 1 */
    case PER_AXIS3: return 3 * N * sizeof(double);
    case PER_VERTEX: return N * sizeof(int);
    case PER_VERTEX_DOUBLE: return N * sizeof(double);
    case KEPT_BITS: return fbf__cull_bitset_bytes(s->N);
    case PER_FACE_EDGE: return 3 * (size_t)s->F;
    case TOOL_SLOTS:
        return (size_t)(capacity ? s->tool_capacity : s->tool_slots) * sizeof(fbf__tool_state);
    case GRAB_SLOTS:
        return (size_t)(capacity ? s->grab_capacity : s->grab_slots) * sizeof(fbf__grab);
    }
    return 0;
}

/* Where array k of f starts in s (NULL: not there). AXES skip the unused index 0. */
static char *array_start(const fbf__state *s, const field *f, int k)
{
    if (f->length == INLINE) return at(s, f);
    if (f->length == AXES) {
        double *a = ((double *const *)at(s, f))[k];
        return a ? (char *)(a + 1) : NULL;
    }
    return *pointer(s, f);
}

static int arrays_of(const field *f) { return f->length == AXES ? f->arrays : 1; }

/* One field from `from` into `to`: an array `from` does not hold is zero in `to` (what a new
 * array holds). */
static void copy_field(fbf__state *to, const fbf__state *from, const field *f)
{
    const size_t bytes = array_bytes(from, f, 0);
    int k;
    if (f->length == TOOL_SLOTS) to->tool_slots = from->tool_slots;
    if (f->length == GRAB_SLOTS) to->grab_slots = from->grab_slots; /* to has the room */
    for (k = 0; k < arrays_of(f); k++) {
        char *dst = array_start(to, f, k);
        const char *src = array_start(from, f, k);
        if (!dst || bytes == 0) continue;
        if (src) memcpy(dst, src, bytes);
        else memset(dst, 0, bytes);
    }
}

/* The fields with flag from `from` into `to`; STEP fields only where a step can change them in
 * the live state (the loads' flags are the host's: a step never changes them). */
static void copy_where(fbf__state *to, const fbf__state *from, const fbf__state *live,
                       unsigned flag)
{
    int i;
    for (i = 0; i < FIELDS; i++) {
        const field *f = &fields[i];
        if (!(f->flags & flag)) continue;
        if (flag == STEP && f->step_changes && !f->step_changes(live)) continue;
        copy_field(to, from, f);
    }
}

void fbf__state_save(fbf__state *snapshot, const fbf__state *live)
{
    copy_where(snapshot, live, live, STEP);
}

void fbf__state_restore(fbf__state *live, const fbf__state *snapshot)
{
    copy_where(live, snapshot, live, STEP);
}

void fbf__state_copy(fbf__state *to, const fbf__state *from)
{
    copy_where(to, from, from, COPY);
}

/* FNV-1a over n bytes. */
static uint64_t fnv1a(uint64_t h, const void *bytes, size_t n)
{
    const unsigned char *c = bytes;
    size_t k;
    for (k = 0; k < n; k++) h = (h ^ c[k]) * 1099511628211u;
    return h;
}

uint64_t fbf__state_hash(const fbf__state *s)
{
    uint64_t h = 14695981039346656037u;
    int i, k;
    for (i = 0; i < FIELDS; i++) {
        const field *f = &fields[i];
        if (!(f->flags & HASH)) continue;
        for (k = 0; k < arrays_of(f); k++) {
            const char *a = array_start(s, f, k);
            if (a) h = fnv1a(h, a, array_bytes(s, f, 0));
        }
    }
    return h;
}

void fbf__state_reset(fbf__state *s)
{
    int i;
    for (i = 0; i < FIELDS; i++) {
        const field *f = &fields[i];
        char *a = array_start(s, f, 0);
        if ((f->flags & RESET) && a) memset(a, f->flags & NO_TOOL ? 0xff : 0, array_bytes(s, f, 0));
    }
}

static int owned(const fbf__state *s, const field *f)
{
    return f->length != INLINE && (s->owns_all || !(f->flags & BORROWED));
}

/* Array k of f in s, allocated (or grown) to what src holds. */
static fbf_status reserve_array(fbf__state *s, const fbf__state *src, const field *f, int k,
                                const fbf_allocator *a)
{
    void **slot = f->length == AXES ? (void **)((double **)at(s, f) + k) : pointer(s, f);
    const void *has = f->length == AXES ? (void *)((double *const *)at(src, f))[k]
                                        : *pointer(src, f);
    size_t bytes = array_bytes(src, f, 1);
    void *grown;
    if (!has) return FBF_OK;
    if (f->length == AXES) bytes += sizeof(double); /* index 0 */
    if (*slot && (f->length != TOOL_SLOTS || s->tool_capacity >= src->tool_capacity))
        return FBF_OK;
    if (!(grown = fbf__calloc(a, bytes ? bytes : 1, 1))) return FBF_E_NOMEM;
    fbf__free(a, *slot);
    *slot = grown;
    if (f->length == TOOL_SLOTS) s->tool_capacity = src->tool_capacity;
    return FBF_OK;
}

fbf_status fbf__state_reserve_like(fbf__state *s, const fbf__state *src, const fbf_allocator *a)
{
    int i, k;
    s->N = src->N;
    s->F = src->F;
    s->nonlinear = src->nonlinear;
    s->recull = src->recull;
    s->owns_all = 1;
    for (i = 0; i < FIELDS; i++) /* a snapshot holds what a step may change */
        for (k = 0; (fields[i].flags & STEP) && fields[i].length != INLINE &&
                    k < arrays_of(&fields[i]); k++) {
            fbf_status st = reserve_array(s, src, &fields[i], k, a);
            if (st != FBF_OK) return st;
        }
    return FBF_OK;
}

void fbf__state_free(fbf__state *s, const fbf_allocator *a)
{
    int i, k;
    for (i = 0; i < FIELDS; i++) {
        const field *f = &fields[i];
        if (!owned(s, f)) continue;
        for (k = 0; k < arrays_of(f); k++) {
            void **slot = f->length == AXES ? (void **)((double **)at(s, f) + k) : pointer(s, f);
            fbf__free(a, *slot);
            *slot = NULL;
        }
    }
}
