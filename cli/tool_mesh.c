/* The tools as triangle surfaces for their own VTK files (cli_tool_surface). */
#include "cli.h"

#include <math.h>

#define SPHERE_RINGS 16
#define SPHERE_SEGMENTS 32

/* v rotated by the unit quaternion q = (x, y, z, w): v + 2w (u x v) + 2 u x (u x v). */
static void rotate(const double q[4], const double v[3], double out[3])
{
    const double u[3] = {q[0], q[1], q[2]}, w = q[3];
    const double c[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                         u[0] * v[1] - u[1] * v[0]};
    const double cc[3] = {u[1] * c[2] - u[2] * c[1], u[2] * c[0] - u[0] * c[2],
                          u[0] * c[1] - u[1] * c[0]};
    int k;
    for (k = 0; k < 3; k++) out[k] = v[k] + 2 * w * c[k] + 2 * cc[k];
}

/* The point local (in the tool's frame) in the world. */
static void place(const double p[3], const double q[4], const double local[3], double *out)
{
    double r[3];
    int k;
    rotate(q, local, r);
    for (k = 0; k < 3; k++) out[k] = p[k] + r[k];
}

static void triangle(int *tri, int *count, int a, int b, int c)
{
    tri[3 * *count] = a, tri[3 * *count + 1] = b, tri[3 * *count + 2] = c;
    ++*count;
}

/* A square of half-size 0.75 diagonal in the plane z = 0 of the tool's frame, centred on the
 * body centre's projection, counter-clockwise seen from the normal (+z of the frame). */
static int plane(const double p[3], const double q[4], const double centre[3], double diagonal,
                 double *xyz, int *tri, int *nt)
{
    static const double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    const double ez[3] = {0, 0, 1};
    double n[3], d[3], local[3], ex[3], ey[3], x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, h;
    int i, k;
    rotate(q, ez, n);
    rotate(q, x, ex), rotate(q, y, ey);
    for (k = 0; k < 3; k++) d[k] = centre[k] - p[k];
    /* the projection's coordinates in the frame's x and y */
    local[0] = d[0] * ex[0] + d[1] * ex[1] + d[2] * ex[2];
    local[1] = d[0] * ey[0] + d[1] * ey[1] + d[2] * ey[2];
    h = diagonal > 0 ? 0.75 * diagonal : 1;
    for (i = 0; i < 4; i++) {
        const double c[3] = {local[0] + h * corners[i][0], local[1] + h * corners[i][1], 0};
        place(p, q, c, xyz + 3 * i);
    }
    *nt = 0;
    triangle(tri, nt, 0, 1, 2), triangle(tri, nt, 0, 2, 3);
    return 4;
}

static int box(const cli_tool *t, const double p[3], const double q[4], double *xyz, int *tri,
               int *nt)
{
    /* corner i: x, y, z signs from its bits 0, 1, 2; faces outward (counter-clockwise seen
     * from outside) */
    static const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                    {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    int i;
    for (i = 0; i < 8; i++) {
        const double c[3] = {(i & 1 ? 1 : -1) * t->half[0], (i & 2 ? 1 : -1) * t->half[1],
                             (i & 4 ? 1 : -1) * t->half[2]};
        place(p, q, c, xyz + 3 * i);
    }
    *nt = 0;
    for (i = 0; i < 6; i++) {
        triangle(tri, nt, faces[i][0], faces[i][1], faces[i][2]);
        triangle(tri, nt, faces[i][0], faces[i][2], faces[i][3]);
    }
    return 8;
}

/* The poles 0 and 1, then ring r (1 .. RINGS-1) segment j at 2 + (r-1) SEGMENTS + j. */
static int sphere(const cli_tool *t, const double p[3], double *xyz, int *tri, int *nt)
{
    const double pi = 3.14159265358979323846;
    int r, j, n = 2;
    xyz[0] = p[0], xyz[1] = p[1], xyz[2] = p[2] + t->radius;
    xyz[3] = p[0], xyz[4] = p[1], xyz[5] = p[2] - t->radius;
    for (r = 1; r < SPHERE_RINGS; r++)
        for (j = 0; j < SPHERE_SEGMENTS; j++, n++) {
            const double th = pi * r / SPHERE_RINGS, ph = 2 * pi * j / SPHERE_SEGMENTS;
            xyz[3 * n] = p[0] + t->radius * sin(th) * cos(ph);
            xyz[3 * n + 1] = p[1] + t->radius * sin(th) * sin(ph);
            xyz[3 * n + 2] = p[2] + t->radius * cos(th);
        }
    *nt = 0;
    for (j = 0; j < SPHERE_SEGMENTS; j++) {
        const int a = j, b = (j + 1) % SPHERE_SEGMENTS, last = 2 + (SPHERE_RINGS - 2) * SPHERE_SEGMENTS;
        triangle(tri, nt, 0, 2 + a, 2 + b);
        triangle(tri, nt, 1, last + b, last + a);
        for (r = 1; r < SPHERE_RINGS - 1; r++) {
            const int up = 2 + (r - 1) * SPHERE_SEGMENTS, down = up + SPHERE_SEGMENTS;
            triangle(tri, nt, up + a, down + a, down + b);
            triangle(tri, nt, up + a, down + b, up + b);
        }
    }
    return n;
}

int cli_tool_surface(const cli_tool *t, const double position[3], const double rotation[4],
                     const double centre[3], double diagonal, double *xyz, int *tri, int *nt)
{
    if (t->shape == FBF_TOOL_PLANE) return plane(position, rotation, centre, diagonal, xyz, tri, nt);
    if (t->shape == FBF_TOOL_BOX) return box(t, position, rotation, xyz, tri, nt);
    if (t->shape == FBF_TOOL_SPHERE) return sphere(t, position, xyz, tri, nt);
    *nt = 0; /* the command line makes no other shape */
    return 0;
}
