/* fbf_body_clone: a second body of the same model sharing the factor in hand (fiberfluid.h). It
 * is made of the original's model (src/model.h: the rest shape, triangles, kept fibers and face
 * neighbours shared, not validated or culled again) and its def and material as they are now,
 * then given the original's fixes and state, then its factor. */
#include "body.h"

#include "common.h"
#include "reactions.h"
#include "cull.h"

#include <string.h>

/* The def of the original as it is now: as created, with its material after any setter. */
static fbf_body_def current_def(const fbf_body *b)
{
    fbf_body_def def = b->model->def;
    def.young[0] = b->p.Yx;
    def.young[1] = b->p.Yy;
    def.young[2] = b->p.Yz;
    def.surface_tension = b->p.gamma;
    def.density = b->now.density.target;
    return def;
}

/* The fixes (not the tools' pins), the state (src/state.h: shape, loads and their targets,
 * reactions, the grabs, the last step's stats). */
static void copy_state(fbf_body *to, const fbf_body *from)
{
    int r;
    for (r = 1; r < from->p.n; r++) to->p.Fixed[r] = from->p.Fixed[r] == 1;
    fbf__state_copy(&to->now, &from->now);
    to->force_pending = from->force_pending;
}

/* The factor in hand, shared when the solver can; else the copy factors at its first step. A
 * pin (an axis only tools held) made the factor's fixed set differ from the copy's: not
 * shared. Between factorizations (nonlinear mode) the next increment makes the copy's matrix
 * anew, as the original's. */
static fbf_status share_factor(fbf_body *to, const fbf_body *from)
{
    fbf_status st;
    int d;
    for (d = 0; d < 3; d++)
        if (from->pin[d]) return FBF_OK;
    if (!from->factored) return FBF_OK; /* new fixes stay constraints: sys keeps its set */
    st = fbf__system_share(&to->sys, &from->sys);
    if (st == FBF_E_UNSUPPORTED) return FBF_OK;
    to->factored = st == FBF_OK;
    return st;
}

/* A copy without the factor has no matrix to take linear mode's reactions with until its
 * first step: it gets them folded now, from the original's (the sums start again at the shape
 * now). */
static fbf_status fold_reactions_into(fbf_body *to, fbf_body *from)
{
    const int N = from->N;
    fbf_status st;
    int i, d;
    if (from->mode != FBF_MODE_LINEAR || !from->now.reaction_moved) return FBF_OK;
    if ((st = fbf__reactions_linear(fbf__body_ctx(from), to->now.reaction)) != FBF_OK) return st;
    for (d = 0; d < 3; d++)
        for (i = 1; i <= N; i++)
            to->now.reaction_base[3 * (i - 1) + d] =
                (d == 0 ? to->p.X : d == 1 ? to->p.Y : to->p.Z)[i] -
                                                 to->rest[d][i];
    memset(to->now.reaction_loads, 0, 3 * (size_t)N * sizeof(double));
    to->now.reaction_base_pressure = to->now.pressure;
    to->now.reaction_moved = 0;
    return FBF_OK;
}

/* Contact forces a removed tool left, which the next step releases (the copy has no contact). */
static int contact_left(const fbf_body *b)
{
    size_t k;
    for (k = 0; b->now.contact_force && k < 3 * (size_t)b->N; k++)
        if (b->now.contact_force[k] != 0.0) return 1;
    return 0;
}

fbf_status fbf_body_clone(fbf_body *b, fbf_body **copy)
{
    fbf_body_def def;
    fbf_body *c = NULL;
    fbf_status st;
    if (copy) *copy = NULL;
    if (!b) return FBF_E_INVALID_ARGUMENT;
    FBF__BEGIN_CHANGE(b, "fbf_body_clone");
    if (!copy) return fbf__body_fail(b, FBF_E_INVALID_ARGUMENT, "clone: copy is NULL");
    if (b->tools_used)
        return fbf__body_fail(b, FBF_E_UNSUPPORTED, "clone: the body has %d tools (a copy "
                              "without them would not be in equilibrium): remove them first",
                              b->tools_used);
    if (contact_left(b))
        return fbf__body_fail(b, FBF_E_UNSUPPORTED, "clone: a removed tool's contact forces "
                              "are still applied (the next step releases them): step first");
    def = current_def(b);
    st = fbf__body_new(&def, b->model, &c, NULL, 0); /* the model shared: nothing made again */
    if (st != FBF_OK) return fbf__body_fail(b, st, "clone: %s", fbf_status_string(st));
    if ((st = fbf__body_copy_grabs(c, b)) == FBF_OK) copy_state(c, b); /* grabs' room first */
    if (st == FBF_OK && b->recull) st = fbf_count_connections(&c->p);
    if (st == FBF_OK) st = fbf__body_geometry(c);
    if (st == FBF_OK) st = share_factor(c, b);
    if (st == FBF_OK) st = fbf__frame_copy(c, b); /* its frames compute as b's */
    if (st == FBF_OK && !c->factored) st = fold_reactions_into(c, b);
    if (st != FBF_OK) {
        fbf_body_destroy(c);
        return fbf__body_fail(b, st, "clone: %s", fbf_status_string(st));
    }
    *copy = c;
    b->error[0] = '\0';
    return FBF_OK;
}
