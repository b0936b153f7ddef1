/* The host API of rigid tools (fiberfluid.h, "Rigid tools"): adding, moving, removing tools and
 * reading what they do. The contact itself is solved per increment (src/contact.c). */
#include "body.h"

#include "common.h"
#include "rows.h"
#include "tool.h"

#include <math.h>
#include <string.h>

static fbf_tool_def tool_defaults(void)
{
    fbf_tool_def d;
    memset(&d, 0, sizeof d);
    d.struct_size = sizeof d;
    d.header_version = FBF_VERSION_NUMBER;
    d.shape = FBF_TOOL_PLANE;
    d.rotation[3] = 1.0;
    d.friction = FBF_FRICTION_NONE;
    return d;
}

fbf_status fbf_tool_def_init(fbf_tool_def *def, size_t size, int header_version)
{
    const fbf_tool_def d = tool_defaults();
    if (!def || size < offsetof(fbf_tool_def, shape) + sizeof(int)) return FBF_E_INVALID_ARGUMENT;
    memcpy(def, &d, size < sizeof d ? size : sizeof d);
    if (size > sizeof d) memset((char *)def + sizeof d, 0, size - sizeof d);
    def->struct_size = size;
    def->header_version = header_version;
    return size <= sizeof d ? FBF_OK : FBF_E_INVALID_ARGUMENT;
}

/* The state's contact arrays (none: the body never had a tool). */
static void free_contact_arrays(fbf_body *b)
{
    fbf__state *s = &b->now;
    fbf__free(&b->allocator, s->contact_force), s->contact_force = NULL;
    fbf__free(&b->allocator, s->contact_tool), s->contact_tool = NULL;
    fbf__free(&b->allocator, s->stick_point), s->stick_point = NULL;
    fbf__free(&b->allocator, s->stick_tool), s->stick_tool = NULL;
}

/* The state's contact arrays, on the first tool. */
static fbf_status contact_arrays(fbf_body *b)
{
    const size_t N = (size_t)b->N;
    fbf__state *s = &b->now;
    if (s->contact_force) return FBF_OK;
    s->contact_force = fbf__calloc(&b->allocator, 3 * N, sizeof(double));
    s->contact_tool = fbf__calloc(&b->allocator, N, sizeof(int));
    s->stick_point = fbf__calloc(&b->allocator, 3 * N, sizeof(double));
    s->stick_tool = fbf__calloc(&b->allocator, N, sizeof(int));
    if (!s->contact_force || !s->contact_tool || !s->stick_point || !s->stick_tool) {
        free_contact_arrays(b);
        return FBF_E_NOMEM;
    }
    memset(s->contact_tool, 0xff, N * sizeof(int)); /* -1: no tool */
    memset(s->stick_tool, 0xff, N * sizeof(int));
    return FBF_OK;
}

/* Room for cap tool slots in b->tools and in the state's tool states. */
static fbf_status grow_tools(fbf_body *b, int cap)
{
    fbf__tool *grown = fbf__calloc(&b->allocator, (size_t)cap, sizeof *grown);
    fbf__tool_state *states = fbf__calloc(&b->allocator, (size_t)cap, sizeof *states);
    if (!grown || !states) {
        fbf__free(&b->allocator, grown);
        fbf__free(&b->allocator, states);
        return FBF_E_NOMEM;
    }
    if (b->tools) memcpy(grown, b->tools, (size_t)b->tool_slots * sizeof *grown);
    if (b->now.tool) memcpy(states, b->now.tool, (size_t)b->tool_slots * sizeof *states);
    fbf__free(&b->allocator, b->tools);
    fbf__free(&b->allocator, b->now.tool);
    b->tools = grown;
    b->now.tool = states;
    b->tool_capacity = b->now.tool_capacity = cap;
    return FBF_OK;
}

/* A free slot (growing the array), or -1 out of memory. */
static int free_slot(fbf_body *b)
{
    int s;
    for (s = 0; s < b->tool_slots; s++)
        if (!b->tools[s].used) return s;
    if (b->tool_slots == b->tool_capacity &&
        grow_tools(b, b->tool_capacity ? 2 * b->tool_capacity : 4) != FBF_OK)
        return -1;
    b->now.tool_slots = b->tool_slots + 1;
    return b->tool_slots++;
}

/* A support function's extent: the largest width of the shape along the frame's axes (1 when
 * the function gives no finite width: the step then refuses its points). It sets libccd's
 * tolerances, so a small shape is measured as finely as a large one. */
static double support_size(const fbf_tool_def *d)
{
    double size = 0.0, hi[3], lo[3], e[3];
    int a, k;
    for (a = 0; a < 3; a++) {
        for (k = 0; k < 3; k++) e[k] = k == a ? 1.0 : 0.0;
        d->support(e, hi, d->support_user);
        e[a] = -1.0;
        d->support(e, lo, d->support_user);
        size = fmax(size, hi[a] - lo[a]); /* fmax drops a NaN width */
    }
    return size > 0.0 && fbf__is_finite(size) ? size : 1.0;
}

static double shape_size(const fbf_tool_def *d)
{
    switch (d->shape) {
    case FBF_TOOL_SUPPORT: return support_size(d);
    case FBF_TOOL_BOX: return 2.0 * fmax(d->half_extents[0], fmax(d->half_extents[1],
                                                                   d->half_extents[2]));
    case FBF_TOOL_SPHERE: return 2.0 * d->radius;
    case FBF_TOOL_CAPSULE: case FBF_TOOL_CYLINDER: return 2.0 * fmax(d->radius, d->half_length);
    default: return 1.0;
    }
}

static fbf_status place(fbf_body *b, int slot, const fbf_tool_def *def)
{
    fbf__tool *t = &b->tools[slot];
    fbf__tool_state *ts = &b->now.tool[slot];
    memset(t, 0, sizeof *t);
    memset(ts, 0, sizeof *ts);
    t->def = *def;
    if (def->shape == FBF_TOOL_HULL) {
        const size_t n = 3 * (size_t)def->point_count;
        size_t k;
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        if (!(t->points = fbf__calloc(&b->allocator, n, sizeof(double)))) return FBF_E_NOMEM;
        memcpy(t->points, def->points, n * sizeof(double));
        for (k = 0; k < n; k++) lo = fmin(lo, def->points[k]), hi = fmax(hi, def->points[k]);
        t->size = hi - lo;
    } else {
        t->size = shape_size(def);
    }
    t->def.points = t->points;
    memcpy(ts->pos, def->position, sizeof ts->pos);
    memcpy(t->target_pos, def->position, sizeof t->target_pos);
    memcpy(ts->rot, def->rotation, sizeof ts->rot);
    memcpy(t->target_rot, def->rotation, sizeof t->target_rot);
    fbf__tool_pose_at(t, ts->pos, ts->rot, 1.0);
    t->used = 1;
    return FBF_OK;
}

fbf_status fbf_body_add_tool(fbf_body *b, const fbf_tool_def *def, int *id)
{
    fbf_tool_def known;
    fbf_status st;
    int slot, first;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_add_tool");
    if (!def || !id) return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "def or id is NULL");
    if (def->struct_size < offsetof(fbf_tool_def, friction) + sizeof(int) ||
        def->struct_size > sizeof known)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "tool def.struct_size = %lu: start "
                              "from fbf_default_tool_def()", (unsigned long)def->struct_size);
    known = *def;
    if ((st = fbf__tool_check(&known, b->error, sizeof b->error)) != FBF_OK) return st;
    first = b->now.contact_force == NULL;
    if ((st = contact_arrays(b)) != FBF_OK || (slot = free_slot(b)) < 0) {
        if (first) free_contact_arrays(b); /* a body that never had a tool has none */
        return fbf__body_fail(b, FBF_E_NOMEM, "out of memory for a tool");
    }
    b->busy = 1; /* a support function is called to measure the shape */
    st = place(b, slot, &known);
    b->busy = 0;
    if (st != FBF_OK) {
        if (slot == b->tool_slots - 1) b->now.tool_slots = --b->tool_slots;
        if (first) free_contact_arrays(b);
        return fbf__body_fail(b, st, "out of memory for the hull's points");
    }
    b->tools_used++;
    *id = slot;
    b->error[0] = '\0';
    return FBF_OK;
}

static fbf__tool *tool_of(fbf_body *b, int id)
{
    return id >= 0 && id < b->tool_slots && b->tools[id].used ? &b->tools[id] : NULL;
}

fbf_status fbf_body_set_tool_pose(fbf_body *b, int id, const double position[3],
                                  const double rotation[4])
{
    fbf__tool *t;
    int k;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_set_tool_pose");
    if (!(t = tool_of(b, id)))
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "tool %d does not exist", id);
    if (!position || !rotation)
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "position or rotation is NULL");
    for (k = 0; k < 3; k++)
        if (!fbf__is_finite(position[k]))
            return fbf__body_fail(b, FBF_E_NOT_FINITE, "tool %d: position %c = %g is not "
                                  "finite", id, "xyz"[k], position[k]);
    if (!fbf__quat_ok(rotation))
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "tool %d: rotation (%g, %g, %g, %g) is "
                              "not a unit quaternion (to 1e-6)", id, rotation[0], rotation[1],
                              rotation[2], rotation[3]);
    memcpy(t->target_pos, position, sizeof t->target_pos);
    memcpy(t->target_rot, rotation, sizeof t->target_rot);
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_remove_tool(fbf_body *b, int id)
{
    fbf__tool *t;
    int i;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_remove_tool");
    if (!(t = tool_of(b, id)))
        return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "tool %d does not exist", id);
    fbf__free(&b->allocator, t->points);
    memset(t, 0, sizeof *t);
    memset(&b->now.tool[id], 0, sizeof b->now.tool[id]);
    for (i = 0; i < b->N; i++) {
        if (b->now.contact_tool[i] == id) b->now.contact_tool[i] = -1; /* its forces go next step */
        if (b->now.stick_tool[i] == id) b->now.stick_tool[i] = -1;
    }
    b->tools_used--;
    b->error[0] = '\0';
    return FBF_OK;
}

fbf_status fbf_body_get_tool_contact(const fbf_body *b, int id, fbf_tool_contact *out)
{
    if (!b || !out || !tool_of((fbf_body *)(void *)b, id)) return FBF_E_INVALID_ARGUMENT;
    *out = b->now.tool[id].contact;
    return FBF_OK;
}

fbf_status fbf_body_get_tool_pose(const fbf_body *b, int id, double position[3],
                                  double rotation[4])
{
    if (!b || !tool_of((fbf_body *)(void *)b, id)) return FBF_E_INVALID_ARGUMENT;
    if (position) memcpy(position, b->now.tool[id].pos, 3 * sizeof *position);
    if (rotation) memcpy(rotation, b->now.tool[id].rot, 4 * sizeof *rotation);
    return FBF_OK;
}

fbf_status fbf_body_get_tool_force(const fbf_body *b, int id, double force[3], double torque[3])
{
    if (!b || !force || !tool_of((fbf_body *)(void *)b, id)) return FBF_E_INVALID_ARGUMENT;
    memcpy(force, b->now.tool[id].contact.force, 3 * sizeof *force);
    if (torque) memcpy(torque, b->now.tool[id].torque, 3 * sizeof *torque);
    return FBF_OK;
}

fbf_status fbf_body_get_contact_forces(const fbf_body *b, double *xyz)
{
    if (!b || !xyz) return FBF_E_INVALID_ARGUMENT;
    if (b->now.contact_force) memcpy(xyz, b->now.contact_force, 3 * (size_t)b->N * sizeof *xyz);
    else memset(xyz, 0, 3 * (size_t)b->N * sizeof *xyz);
    return FBF_OK;
}

void fbf__body_free_tools(fbf_body *b)
{
    int s;
    for (s = 0; s < b->tool_slots; s++) fbf__free(&b->allocator, b->tools[s].points);
    fbf__free(&b->allocator, b->tools);
    fbf__contact_free(&b->contact, &b->allocator);
}

/* Vertex v (1-based) sticks to the tool in slot at the point of the tool where it is now. */
static void stick(fbf_body *b, int v, int slot)
{
    const double x[3] = {b->p.X[v], b->p.Y[v], b->p.Z[v]};
    fbf__tool_to_frame(&b->tools[slot], x, b->now.stick_point + 3 * (v - 1));
    b->now.stick_tool[v - 1] = slot;
}

/* The torque of vertex v's contact force on the tool in slot, about the tool frame's origin:
 * (x_v - origin) x (-f_v). */
static void add_torque(fbf_body *b, int v, int slot)
{
    const double *f = b->now.contact_force + 3 * (v - 1), *o = b->now.tool[slot].pos;
    const double r[3] = {b->p.X[v] - o[0], b->p.Y[v] - o[1], b->p.Z[v] - o[2]};
    double *t = b->now.tool[slot].torque;
    t[0] -= r[1] * f[2] - r[2] * f[1];
    t[1] -= r[2] * f[0] - r[0] * f[2];
    t[2] -= r[0] * f[1] - r[1] * f[0];
}

/* After an accepted increment: the tools' poses reached, the contact forces, each tool's sums. */
void fbf__body_commit_contact(fbf_body *b)
{
    const fbf__contact *c = &b->contact;
    int s, j, d;
    for (s = 0; s < b->tool_slots; s++) {
        const fbf__tool *t = &b->tools[s];
        fbf__tool_state *ts = &b->now.tool[s];
        if (!t->used) continue;
        memcpy(ts->pos, t->pos, sizeof t->pos);
        memcpy(ts->rot, t->rot, sizeof t->rot);
        memset(&ts->contact, 0, sizeof ts->contact);
        memset(ts->torque, 0, sizeof ts->torque);
        ts->contact.iterations = c->iterations;
    }
    memcpy(b->now.contact_force, c->pending, 3 * (size_t)b->N * sizeof(double));
    for (j = 0; j < b->N; j++) b->now.contact_tool[j] = -1;
    for (j = 0; j < c->k; j++) {
        const fbf__tool *t = &b->tools[c->tool[j]];
        fbf_tool_contact *tc = &b->now.tool[c->tool[j]].contact;
        const int v = c->vertex[j];
        if (c->kind[j] != FBF__ROW_PUSH || !(c->lambda[j] > 0.0)) continue;
        b->now.contact_tool[v - 1] = c->tool[j];
        if (t->def.friction == FBF_FRICTION_STICK && b->now.stick_tool[v - 1] != c->tool[j])
            stick(b, v, c->tool[j]); /* it touched in this increment: it holds from now on */
        for (d = 0; d < 3; d++) tc->force[d] -= b->now.contact_force[3 * (v - 1) + d];
        add_torque(b, v, c->tool[j]);
        tc->area += b->p.PerpendicularVertex[v];
        tc->active_vertices++;
    }
    for (j = 0; j < b->N; j++) /* released vertices let go */
        if (b->now.contact_tool[j] < 0) b->now.stick_tool[j] = -1;
    for (s = 0; s < b->tool_slots; s++) {
        fbf_tool_contact *tc = &b->now.tool[s].contact;
        /* hypot: |f| without overflow, for forces near the largest double */
        const double f = hypot(hypot(tc->force[0], tc->force[1]), tc->force[2]);
        tc->mean_pressure = tc->area > 0.0 ? f / tc->area : 0.0;
    }
}

/* The tools' poses for the increment ending at fraction f of what remains. */
void fbf__body_pose_tools(fbf_body *b, double f)
{
    int s;
    for (s = 0; s < b->tool_slots; s++)
        if (b->tools[s].used)
            fbf__tool_pose_at(&b->tools[s], b->now.tool[s].pos, b->now.tool[s].rot, f);
}
