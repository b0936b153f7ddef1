/* The def every example starts from: the defaults, a mesh and an isotropic material. */
#ifndef FBF_EXAMPLE_DEF_H
#define FBF_EXAMPLE_DEF_H

#include <fiberfluid.h>

static inline fbf_body_def example_def(const fbf_mesh *m, double young, double surface_tension,
                                       double density)
{
    fbf_body_def def = fbf_default_body_def();
    def.vertex_count = m->vertex_count;
    def.positions = m->positions;
    def.triangle_count = m->triangle_count;
    def.triangles = m->triangles;
    def.young[0] = def.young[1] = def.young[2] = young;
    def.surface_tension = surface_tension;
    def.density = density;
    return def;
}

#endif
