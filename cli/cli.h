/* The command line `fiberfluid`: what its files share. Only the public header is used. */
#ifndef FBF_CLI_H
#define FBF_CLI_H

#include <fiberfluid.h>

#include <stdio.h>

/* Exit codes. */
#define CLI_OK 0
#define CLI_REFUSED 1 /* the library refused (a status and its message are printed) */
#define CLI_USAGE 2   /* the command line is wrong (one line and "see fiberfluid --help") */

/* The material of `fiberfluid run` unless given: the Python package's (and the paper's sphere's),
 * not the library's fbf_default_body_def (Y = 1, gamma = 0). */
#define CLI_DEFAULT_YOUNG 3.0
#define CLI_DEFAULT_SURFACE_TENSION 3.0
#define CLI_DEFAULT_DENSITY 1.0

#define CLI_MAX_ITEMS 32 /* --fix, --force, --tool, --grab each at most this often */
#define CLI_MESSAGE 512
/* A file's path holds at most CLI_PATH - 1 bytes and its name (the last part) CLI_NAME_MAX: Linux's
 * PATH_MAX (with the NUL) and NAME_MAX. A run refuses, before it starts, an --out and a --name
 * whose files would not fit: a path is never cut (a cut one names another file). */
#define CLI_PATH 4096
#define CLI_NAME_MAX 255

/* ---- selections (select.c) ------------------------------------------------------------------ */
/* A selection's grammar is the library's (fbf_select_vertices, fiberfluid.h): these wrap it. */
typedef struct cli_selection {
    const char *spec; /* as given (the caller keeps it alive) */
    int allow_axes;   /* whether a ":xyz" suffix was allowed */
    unsigned axes;    /* FBF_AXIS_* from a ":xyz" suffix; FBF_AXIS_ALL without */
} cli_selection;

/* Parses SEL[:AXES] (SEL: TERM[&TERM...]); allow_axes 0 refuses the suffix. 0 on success,
 * else -1 with a message in error (CLI_MESSAGE bytes). */
int cli_selection_parse(const char *spec, int allow_axes, cli_selection *out, char *error);
/* Sets mark[i] to 1 for the vertices the selection takes and 0 for the others; returns how
 * many, or -1 with a message (an index out of range). up_axis: 0, 1, 2 for top and bottom. */
int cli_selection_apply(const cli_selection *sel, int n, const double *xyz, int up_axis,
                        unsigned char *mark, char *error);

/* ---- tools (tools.c) ------------------------------------------------------------------------ */
typedef struct cli_tool {
    const char *spec;
    fbf_tool_shape shape;    /* PLANE, BOX, SPHERE */
    double point[3];         /* PLANE: a point on it; BOX, SPHERE: the centre */
    double normal[3];        /* PLANE: out of the solid, toward the body */
    double half[3], radius;  /* BOX, SPHERE */
    double move[3];          /* the translation over the whole run */
    int anchor_axis;         /* PLANE given as x=min... : the axis, else -1 */
    int anchor_side;         /* -1 min, +1 max */
    double anchor_offset;    /* added to the mesh's min or max */
    int has_normal, has_point;
    fbf_friction friction;
} cli_tool;

int cli_tool_parse(const char *spec, cli_tool *out, char *error);
/* Resolves min/max anchors on the rest mesh; fills the tool def at the pose of step s of
 * steps. */
void cli_tool_resolve(cli_tool *tool, int n, const double *xyz);
void cli_tool_pose(const cli_tool *tool, int s, int steps, double position[3],
                   double rotation[4]);
fbf_tool_def cli_tool_def(const cli_tool *tool);
const char *cli_tool_shape_name(fbf_tool_shape shape);

/* ---- parsing helpers (parse.c) -------------------------------------------------------------- */
/* A finite number taking the whole string. 0 on success. */
int cli_number(const char *s, double *out);
/* count comma-separated finite numbers taking the whole string. 0 on success. */
int cli_numbers(const char *s, int count, double *out);
int cli_integer(const char *s, long lo, long hi, int *out);
/* The name among names[0..count-1] nearest to word, else NULL: for "did you mean". The edit
 * distance must be small for the word's length: at most half of it up to 6 characters (and at
 * most 2), a third of it beyond; so nothing for "" (a bare "--"), and "rn" -> "run" but not
 * "ab" -> "bc". */
const char *cli_nearest(const char *word, size_t len, const char *const *names, int count);
/* The length (1 to 4) of the UTF-8 character at s, or 0 for a byte that does not start a valid
 * one (an overlong form, a surrogate, past U+10FFFF, cut short) and for the NUL. */
int cli_utf8_length(const unsigned char *s);
/* text into buf (size bytes), whole when it fits, else its start, "..." and its end (cut
 * between UTF-8 characters): a path too long for a message still shows both ends. */
void cli_abbreviate(char *buf, size_t size, const char *text);
/* text as one POSIX shell word, as a user would paste it: as it is when it holds only
 * characters no shell treats specially, else in single quotes (a ' as '\''); a word starting
 * with '-' gets "./" before it (it would read as an option). malloc'ed; NULL without memory. */
char *cli_shell_word(const char *text);

/* ---- run (run.c, run_options.c) ------------------------------------------------------------- */
typedef struct cli_force {
    char text[256];        /* the selection, before '=' */
    cli_selection where;
    double f[3]; /* on each selected vertex, at the end of the run */
} cli_force;

typedef struct cli_grab {
    double point[3], radius; /* the vertices within radius of point held (fbf_body_grab_ex) */
    fbf_grab_falloff falloff;
    double move[3];          /* the grab's displacement at the end of the run */
} cli_grab;

/* The displacement of a grab at step s of steps: s/steps of its move, computed as move * s /
 * steps (as the loads). */
void cli_grab_displacement(const cli_grab *grab, int s, int steps, double d[3]);

typedef struct cli_run_options {
    const char *mesh, *out_dir, *name, *length_unit, *force_unit, *pressure_unit;
    fbf_body_def def; /* material, mode, solver, ... (mesh filled in at run) */
    int fix_count, force_count, tool_count, grab_count;
    cli_selection fixes[CLI_MAX_ITEMS];
    cli_force forces[CLI_MAX_ITEMS];
    cli_tool tools[CLI_MAX_ITEMS];
    cli_grab grabs[CLI_MAX_ITEMS];
    double gravity[3];
    int steps, increments, every, up_axis;
    int quiet, json, write_obj, write_vtk, write_svg;
    int formats;         /* CLI_FORMAT_* bits of --format; written when write_vtk */
    int vtk_legacy;      /* --vtk-legacy: CLI_FORMAT_VTK added to formats */
    const char *csv;     /* --csv FILE: the history as a table, or NULL */
    int argc;            /* the arguments after "run", for the JSON's inputs */
    char **argv;
    double view[3];
} cli_run_options;

/* Fills the options from argv (after "run"); CLI_OK, or CLI_USAGE with the message printed. A
 * --help prints the usage and sets *done. */
int cli_run_parse(int argc, char **argv, cli_run_options *o, int *done);
int cli_run(cli_run_options *o); /* resolves the tools' anchors on the mesh */
void cli_usage(FILE *out);
/* The help of one command (run, check, repair); 0, or -1 for no such command. */
int cli_command_usage(const char *cmd, FILE *out);
/* Prints "fiberfluid CMD: message" (or "fiberfluid: message" for a NULL cmd) and
 * "see fiberfluid --help" on stderr; returns CLI_USAGE. */
int cli_usage_error(const char *cmd, const char *message);

/* ---- check and repair (mesh_cmd.c, obj_lenient.c) ------------------------------------------- */
/* What the lenient reader saw beyond the mesh. */
typedef struct cli_lenient_info {
    int short_faces; /* f lines of fewer than 3 corners (not in the mesh) */
    int zero_indices; /* face corners 0 (kept as the out-of-range index -1) */
} cli_lenient_info;
/* Reads `v` and `f` lines (a, a/b, a//c, a/b/c; negative indices; polygons fanned (v0, vi, vi+1)
 * as fbf_mesh_load_obj does) without validating them: NaN coordinates, indices out of range (kept
 * as they are; 0 becomes -1) and faces of fewer than 3 corners (skipped, counted) are let through
 * for fbf_mesh_check to count. The arrays are malloc'ed (the mesh's allocator unset:
 * fbf_mesh_free frees them). 0 on success; -1 with a message when the file cannot be read as
 * OBJ at all (missing, a NUL byte, a `v` or `f` line that does not parse, no `v` line). */
int cli_obj_lenient(const char *path, fbf_mesh *out, cli_lenient_info *info, char *error,
                    size_t error_size);
int cli_check(int argc, char **argv);
int cli_repair(int argc, char **argv);

/* ---- pictures (picture.c), with examples/common/svg.h ------------------------------------ */
typedef struct cli_picture {
    const char *path, *title, *note;
    const cli_run_options *o; /* units, view, up axis, tools */
    int vertex_count, triangle_count;
    const double *rest, *deformed, *applied, *contact;
    const int *triangles;
    const unsigned *fixed;
    double pressure, volume_ratio;
} cli_picture;

/* The rest/deformed figure; 0 on success. */
int cli_write_picture(const cli_picture *p);

/* What the run measured after each step s = 0..steps (index s). */
typedef struct cli_history {
    int steps, tool_count;
    const double *pressure;     /* steps + 1 */
    const double *volume_error; /* V/V0 - 1, steps + 1 */
    const double *tool_force;   /* (steps + 1) * tool_count: the push along the plane's
                                   normal, |F| for the other shapes */
} cli_history;

/* Writes <base>_pressure.svg, <base>_volume.svg and, with tools, <base>_force.svg; calls
 * wrote(path, user) for each file written. 0 on success. */
int cli_write_plots(const char *base, const cli_run_options *o, const cli_history *h,
                    void (*wrote)(const char *path, void *user), void *user);

/* ---- output (vtk.c, tool_mesh.c, json.c) ------------------------------------------------ */
/* The VTK files a run writes (--format): bits. */
#define CLI_FORMAT_VTP 1 /* XML PolyData, the default */
#define CLI_FORMAT_VTU 2 /* XML UnstructuredGrid of triangles (meshio reads it; not .vtp) */
#define CLI_FORMAT_VTK 4 /* legacy ASCII, an UNSTRUCTURED_GRID of triangles */
#define CLI_MAX_ARRAYS 8
#define CLI_MAX_FIELDS 16

typedef struct cli_point_array {
    const char *name;
    int components;         /* of values */
    const double *values;   /* components per point, or NULL: */
    const unsigned *flags;  /* one integer per point */
} cli_point_array;

typedef struct cli_field_value { /* one tuple of field data */
    const char *name;
    int components, integer;
    double value[3];
} cli_field_value;

typedef struct cli_surface {
    const char *title;
    int vertex_count, triangle_count;
    const double *positions;
    const int *triangles;
    int array_count, field_count;
    cli_point_array arrays[CLI_MAX_ARRAYS];
    cli_field_value fields[CLI_MAX_FIELDS];
} cli_surface;

/* 1 when s is UTF-8 of characters that XML 1.0 allows, with no control character (so it can go
 * into an XML file's attribute or comment, a legacy .vtk's title line and an SVG text). */
int cli_xml_text_ok(const char *s);
/* One format's file, every number %.17g. 0 on success. */
int cli_write_surface(const char *path, int format, const cli_surface *s);

typedef struct cli_pvd_entry {
    double time;
    int part;         /* 0 the body, 1 + t tool t */
    char file[300];   /* relative to the .pvd, without the extension */
} cli_pvd_entry;

/* The collection of the entries' files, each file.ext (escaped for XML; the comment's "--"
 * spaced out). 0 on success. */
int cli_write_pvd(const char *path, const char *ext, const char *comment, int count,
                  const cli_pvd_entry *e);

/* A tool's surface at a pose as triangles (outward), for its own file: a plane as a square patch
 * centred on the body's projection and sized to the body (centre and diagonal of its bounding
 * box), a box's 12 triangles, a sphere as a 16 x 32 latitude-longitude mesh. */
#define CLI_TOOL_MAX_VERTICES 512
#define CLI_TOOL_MAX_TRIANGLES 1024
int cli_tool_surface(const cli_tool *tool, const double position[3], const double rotation[4],
                     const double body_centre[3], double body_diagonal, double *xyz, int *tri,
                     int *triangle_count);

/* A small JSON writer on a FILE: values separated by commas as they come. */
typedef struct cli_json {
    FILE *out;
    int depth, first[16];
} cli_json;

void json_open(cli_json *j, FILE *out, char bracket);
void json_close(cli_json *j, char bracket);
void json_key(cli_json *j, const char *key); /* in an object: "key": before the value */
void json_number(cli_json *j, double v);     /* %.17g; NaN and infinities as null */
void json_int(cli_json *j, long long v);
void json_string(cli_json *j, const char *s);
void json_vector(cli_json *j, const double v[3]);

#endif
