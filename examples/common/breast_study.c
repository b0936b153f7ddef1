#include "example_def.h"
#include "breast_study.h"

#include <math.h>
#include <stdlib.h>

breast_params breast_default_params(void)
{
    breast_params p;
    p.segments = 18;
    p.rings = 6;
    p.radius = 0.07;
    p.height = 0.07;
    p.young = 800.0;
    p.surface_tension = 0.0;
    p.density = 1000.0;
    p.gravity = 10.0;
    p.paper_scheme = 0;
    return p;
}

static fbf_status make_body(const breast_params *prm, const fbf_mesh *m, fbf_body **out)
{
    fbf_body_def def = example_def(m, prm->young, prm->surface_tension, prm->density);
    fbf_status st;
    int i;
    if (prm->paper_scheme) {
        def.volume = FBF_VOLUME_PAPER;
        def.stepping = FBF_STEPPING_EULER;
        def.bc = FBF_BC_PENALTY;
        def.refactor_iterations = 0; /* the paper factors every increment (nonlinear mode) */
    }
    if ((st = fbf_body_create(&def, out)) != FBF_OK) return st;
    for (i = 0; i < m->vertex_count; i++) /* the chest wall: the flat base z = 0 */
        if (m->positions[3 * i + 2] == 0.0 && (st = fbf_body_fix(*out, i, FBF_AXIS_ALL)) != FBF_OK)
            return st;
    return FBF_OK;
}

/* Eq. 9: mean |u_i| over the vertices / diagonal of the rest bounding box. */
static double eq9_residual(const fbf_mesh *m, const double *final_xyz)
{
    double lo[3], hi[3], sum = 0.0, diag;
    int i, k;
    for (k = 0; k < 3; k++) lo[k] = hi[k] = m->positions[k];
    for (i = 0; i < m->vertex_count; i++) {
        double d2 = 0.0;
        for (k = 0; k < 3; k++) {
            double x = m->positions[3 * i + k];
            lo[k] = x < lo[k] ? x : lo[k];
            hi[k] = x > hi[k] ? x : hi[k];
            d2 += (final_xyz[3 * i + k] - x) * (final_xyz[3 * i + k] - x);
        }
        sum += sqrt(d2);
    }
    diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
    return sum / m->vertex_count / diag;
}

static double largest_displacement(const fbf_mesh *m, const double *xyz)
{
    double worst = 0.0;
    int i, k;
    for (i = 0; i < m->vertex_count; i++) {
        double d2 = 0.0;
        for (k = 0; k < 3; k++) d2 += pow(xyz[3 * i + k] - m->positions[3 * i + k], 2);
        if (sqrt(d2) > worst) worst = sqrt(d2);
    }
    return worst;
}

static fbf_status compress_and_release(fbf_body *b, int n, double g, double *compressed)
{
    const double toward_chest[3] = {0.0, 0.0, -g}, none[3] = {0.0, 0.0, 0.0};
    fbf_status st;
    if ((st = fbf_body_set_acceleration(b, toward_chest)) != FBF_OK) return st;
    if ((st = fbf_body_step(b, n)) != FBF_OK) return st;
    if ((st = fbf_body_get_positions(b, compressed)) != FBF_OK) return st;
    if ((st = fbf_body_set_acceleration(b, none)) != FBF_OK) return st;
    return fbf_body_step(b, n);
}

fbf_status breast_study(const breast_params *prm, int n, double *residual, fbf_mesh *mesh,
                        double **compressed, double *max_displacement)
{
    fbf_mesh m;
    fbf_body *b = NULL;
    double *squeezed = NULL, *final_xyz = NULL;
    fbf_status st = fbf_mesh_dome(prm->segments, prm->rings, prm->radius, prm->height, NULL, &m);
    if (st != FBF_OK) return st;
    squeezed = malloc(3 * sizeof(double) * (size_t)m.vertex_count);
    final_xyz = malloc(3 * sizeof(double) * (size_t)m.vertex_count);
    if (!squeezed || !final_xyz) st = FBF_E_NOMEM;
    if (st == FBF_OK) st = make_body(prm, &m, &b);
    if (st == FBF_OK) st = compress_and_release(b, n, prm->gravity, squeezed);
    if (st == FBF_OK) st = fbf_body_get_positions(b, final_xyz);
    if (st == FBF_OK) {
        *residual = eq9_residual(&m, final_xyz);
        if (max_displacement) *max_displacement = largest_displacement(&m, squeezed);
    }
    fbf_body_destroy(b);
    free(final_xyz);
    if (st == FBF_OK && compressed) *compressed = squeezed;
    else free(squeezed);
    if (st == FBF_OK && mesh) *mesh = m;
    else fbf_mesh_free(&m);
    return st;
}
