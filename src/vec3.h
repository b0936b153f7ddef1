/* Small helpers on double[3] vectors, one home for the dot and cross products, norms and face
 * normals of the geometry, validation, culling and segment-triangle code. Each helper is written
 * out component by component in a fixed order (x, then y, then z; no fused or reordered terms),
 * so callers that compute the same expression through it get the same bits. Outputs may not
 * alias inputs unless a helper says so. */
#ifndef FBF_VEC3_H
#define FBF_VEC3_H

#include <math.h>

/* out = a - b (out may be a or b). */
static inline void fbf__vec3_sub(const double a[3], const double b[3], double out[3])
{
    out[0] = a[0] - b[0];
    out[1] = a[1] - b[1];
    out[2] = a[2] - b[2];
}

/* a . b = (a0 b0 + a1 b1) + a2 b2. */
static inline double fbf__vec3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* out = a x b (out must not be a or b). */
static inline void fbf__vec3_cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* |a| = sqrt(a . a). */
static inline double fbf__vec3_norm(const double a[3]) { return sqrt(fbf__vec3_dot(a, a)); }

/* Scales a to unit length (each component divided by |a|) and returns the old length |a|. When
 * that length is not positive (0, or NaN) a is left unchanged. */
static inline double fbf__vec3_normalise(double a[3])
{
    double len = fbf__vec3_norm(a);
    if (len > 0) {
        a[0] /= len;
        a[1] /= len;
        a[2] /= len;
    }
    return len;
}

/* out = (b - a) x (c - a): the normal of triangle (a, b, c), unnormalised, twice the area
 * vector; outward for a counter-clockwise face seen from outside. out must not be a, b or c. */
static inline void fbf__triangle_normal(const double a[3], const double b[3], const double c[3],
                                        double out[3])
{
    double u[3], v[3];
    fbf__vec3_sub(b, a, u);
    fbf__vec3_sub(c, a, v);
    fbf__vec3_cross(u, v, out);
}

/* out = (b - a) x (c - a) / 2: the area vector of triangle (a, b, c), |out| its area (each
 * component of fbf__triangle_normal times 0.5). out must not be a, b or c. */
static inline void fbf__triangle_area_vector(const double a[3], const double b[3],
                                             const double c[3], double out[3])
{
    fbf__triangle_normal(a, b, c, out);
    out[0] *= 0.5;
    out[1] *= 0.5;
    out[2] *= 0.5;
}

#endif
