/* A small SVG writer for the examples: two views of a triangle mesh side by side (rest and
 * deformed), triangles drawn back to front (painter's algorithm), coloured by the displacement
 * magnitude of their vertices, with a colour bar; and a curve y(x) on axes with ticks. Uses only
 * the C standard library. */
#ifndef FBF_EXAMPLE_SVG_H
#define FBF_EXAMPLE_SVG_H

/* rest, deformed: 3*vertex_count doubles; triangles: 3*triangle_count 0-based indices.
 * view: direction the camera looks along; up: the world direction shown upwards (neither need be
 * unit). Returns 0 on success. */
int svg_write_pair(const char *path, const char *title, int vertex_count, const double *rest,
                   const double *deformed, int triangle_count, const int *triangles,
                   const double view[3], const double up[3]);

/* The n points (x[i], y[i]) joined in order, with markers, on axes with ticks at round values
 * and the labels given (plain text, without &, < or >). Returns 0 on success. */
int svg_write_curve(const char *path, const char *title, const char *xlabel, const char *ylabel,
                    int n, const double *x, const double *y);

#endif
