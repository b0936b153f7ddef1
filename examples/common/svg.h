/* A small SVG writer for the examples and the command line (C standard library only).
 *
 * - svg_write_scene: two views of a triangle mesh side by side, rest and deformed, with one
 *   orthographic camera and one scale for both (a scale bar in the caller's length unit),
 *   triangles drawn back to front (painter's algorithm) and coloured by the displacement
 *   magnitude of their vertices (a colour bar), fixed vertices as small squares, up to two sets
 *   of vertex forces as arrows, rigid tools (planes as patches that are lines when seen edge-on,
 *   boxes, spheres) at their rest and final poses, and P and V/V0 written under the panels.
 * - svg_write_plot: one or two series y(x) on axes with round ticks, linear or logarithmic y,
 *   labels with units and a legend.
 * svg_write_pair and svg_write_curve are the one-call forms of the two (bare figure, one
 * series). Text arguments are plain text: &, < and > are escaped here. */
#ifndef FBF_EXAMPLE_SVG_H
#define FBF_EXAMPLE_SVG_H

/* Tool shapes as drawn (the library's FBF_TOOL_PLANE, BOX and SPHERE). */
typedef enum svg_tool_shape { SVG_TOOL_PLANE, SVG_TOOL_BOX, SVG_TOOL_SPHERE } svg_tool_shape;

/* One rigid tool at two poses: rest_* in the rest panel, * in the deformed panel. */
typedef struct svg_tool {
    svg_tool_shape shape;
    double rest_center[3], center[3]; /* PLANE: a point of the plane; BOX, SPHERE: the centre */
    double normal[3];   /* PLANE: the normal pointing out of the solid (toward the body) */
    double half[3];     /* BOX: half extents along the box's own axes */
    double rotation[4]; /* BOX: unit quaternion x, y, z, w from the box's axes to the world's */
    double radius;      /* SPHERE */
} svg_tool;

/* One set of arrows, one per vertex with a nonzero vector, drawn from (or to) the vertex in the
 * deformed panel; the longest is an eighth of the panel, the legend gives its length. */
typedef struct svg_arrows {
    const double *vectors; /* NULL (none) or 3*vertex_count */
    const char *label;     /* e.g. "applied force" */
    const char *unit;      /* e.g. "N"; NULL: none written */
    int to_vertex;         /* nonzero: the head at the vertex (a push from outside) */
} svg_arrows;

typedef struct svg_scene {
    const char *title;
    const char *length_unit;    /* scale bar and colour bar: "mm"; NULL: "(model units)" */
    const char *rest_label;     /* NULL: "rest" */
    const char *deformed_label; /* NULL: "deformed" */
    const char *note;           /* NULL or one more line under the figure */
    int vertex_count;
    const double *rest, *deformed; /* 3*vertex_count each */
    int triangle_count;
    const int *triangles;          /* 3*triangle_count, 0-based, counter-clockwise outside */
    double view[3]; /* the direction the camera looks along (need not be unit) */
    double up[3];   /* the world direction shown upwards */
    const unsigned *fixed;  /* NULL or vertex_count axis bits: nonzero ones marked */
    svg_arrows arrows[2];   /* drawn when vectors is not NULL */
    int tool_count;
    const svg_tool *tools;
    double pressure;            /* NaN (svg_scene_init): not written */
    const char *pressure_unit;  /* NULL: none written */
    double volume_ratio;        /* V/V0; NaN: not written */
    int rest_outline;           /* nonzero (svg_scene_init): the rest shape's silhouette dashed
                                   over the deformed panel */
} svg_scene;

/* Zeroes the scene; pressure and volume_ratio NaN, rest_outline 1, the camera from the side
 * with z up: view (-1, 2, -0.4), up (0, 0, 1). */
void svg_scene_init(svg_scene *scene);
/* Returns 0 on success, -1 when the file cannot be written or memory is short. */
int svg_write_scene(const char *path, const svg_scene *scene);

/* rest, deformed: 3*vertex_count doubles; triangles: 3*triangle_count 0-based indices.
 * view: direction the camera looks along; up: the world direction shown upwards (neither need be
 * unit). The scene with nothing else. Returns 0 on success. */
int svg_write_pair(const char *path, const char *title, int vertex_count, const double *rest,
                   const double *deformed, int triangle_count, const int *triangles,
                   const double view[3], const double up[3]);

#define SVG_MAX_SERIES 2
typedef struct svg_series {
    int n;
    const double *x, *y; /* n points joined in order; non-finite ones (and, on a log axis,
                            non-positive ones) are left out and break the line, but for y
                            exactly 0 on a log y axis: an open triangle at the axis's bottom,
                            explained by a note over the plot */
    const char *label;   /* legend text; NULL: no legend entry */
} svg_series;

typedef struct svg_plot {
    const char *title;
    const char *xlabel, *ylabel; /* with the units: "thickness (mm)" */
    int series_count;            /* 1 .. SVG_MAX_SERIES */
    svg_series series[SVG_MAX_SERIES];
    int log_x;       /* nonzero: logarithmic x axis, ticks at the powers of ten */
    int log_y;       /* nonzero: logarithmic y axis, ticks at the powers of ten */
    int y_from_zero; /* linear y: the axis includes 0 (svg_plot_init sets it) */
} svg_plot;

void svg_plot_init(svg_plot *plot);
int svg_write_plot(const char *path, const svg_plot *plot);

/* The n points (x[i], y[i]) joined in order, with markers, on axes with ticks at round values
 * (y from 0) and the labels given. Returns 0 on success. */
int svg_write_curve(const char *path, const char *title, const char *xlabel, const char *ylabel,
                    int n, const double *x, const double *y);

#endif
