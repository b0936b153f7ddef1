/* The read-outs under their get_ names (fiberfluid.h, "Read-outs"). Each calls the function
 * under its old name (fiberfluid.h, "Old names (aliases, kept until 1.0)"), which keeps its
 * definition where it was: one body of code, two exported names, the same result for every
 * argument, NULL included. When the old names go (1.0), their bodies move here. */
#include "fiberfluid.h"

int fbf_body_get_vertex_count(const fbf_body *body) { return fbf_body_vertex_count(body); }

int fbf_body_get_triangle_count(const fbf_body *body) { return fbf_body_triangle_count(body); }

long long fbf_body_get_fiber_count(const fbf_body *body) { return fbf_body_fiber_count(body); }

double fbf_body_get_pressure(const fbf_body *body) { return fbf_body_pressure(body); }

double fbf_body_get_volume(const fbf_body *body) { return fbf_body_volume(body); }

double fbf_body_get_rest_volume(const fbf_body *body) { return fbf_body_rest_volume(body); }

int fbf_body_get_fixed_axes(const fbf_body *body, int vertex)
{
    return fbf_body_is_fixed(body, vertex);
}

const char *fbf_body_get_last_error(const fbf_body *body) { return fbf_body_last_error(body); }

uint64_t fbf_body_get_state_hash(const fbf_body *body) { return fbf_body_state_hash(body); }
