/*
 * fiberfluid: soft tissue as a closed surface of elastic fibers filled with incompressible fluid
 * (the Costa method; Sardinha, Oyama, Maroja and Costa, Source Code Biol. Med. 11:7, 2016).
 *
 * Conventions of this header (the host ABI):
 * - Every index is 0-based: vertex v is positions[3v..3v+2], triangle t is triangles[3t..3t+2].
 *   (The paper layer, <fiberfluid/paper.h>, is 1-based like the paper.)
 * - Units are the caller's, but consistent: with lengths in m, forces in kN and Young's modulus in
 *   kPa, the density is in t/m^3 (the paper's sphere uses 1 for water).
 * - Every call that can fail returns an fbf_status. On failure the body is exactly as it was
 *   before the call, and fbf_body_get_last_error() names what was wrong.
 * - fiberfluid has no global mutable state: distinct bodies may be used from distinct threads at
 *   the same time; one body must not be used by two threads at once. Some read-outs of a const
 *   body fill a cache on their first call after a change of the state (fbf_body_get_reactions,
 *   fbf_body_get_grab_force, fbf_body_get_vertex_areas: each says so), so two threads reading
 *   one body at once need the host's lock around those calls too.
 * - Callbacks (progress, support functions, the strain law) must not call back into the body that
 *   runs them: such a call is refused with FBF_E_INVALID_ARGUMENT and a message, and changes
 *   nothing (fbf_body_destroy from a callback does nothing); the call that runs the callback goes
 *   on. Read-outs are allowed, except fbf_body_get_reactions (it needs the step's scratch).
 * - Memory: every allocation that fiberfluid itself makes for a body goes through the body's
 *   allocator. SuiteSparse and libccd, where used, keep their own process-wide allocators.
 * - Nothing in the library prints, exits or aborts.
 */
#ifndef FIBERFLUID_H
#define FIBERFLUID_H

#include <stddef.h>
#include <stdint.h>

/* Contents, by concern:
 *   1. Versions, status, allocator
 *   2. Meshes: load, save, generators, check, repair
 *   3. Bodies: the def, create, clone, destroy, errors
 *   4. Boundary conditions and loads: fixes, forces, accelerations, displacements, setters,
 *      grabs
 *   5. Stepping
 *   6. Rigid tools
 *   7. Read-outs (fbf_body_get_*)
 *   8. Advanced: solvers, refactoring, the state hash, timings, step statistics
 *   9. Old names (aliases, kept until 1.0)
 * The paper's routines, on its 1-based arrays: <fiberfluid/paper.h>. */

/* =============================================================================================
 * 1. Versions, status, allocator.
 */

/* The one source of the version (the Makefile reads these three lines). */
#define FBF_VERSION_MAJOR 0
#define FBF_VERSION_MINOR 8
#define FBF_VERSION_PATCH 0
#define FBF_STRINGIFY_(x) #x
#define FBF_STRINGIFY(x) FBF_STRINGIFY_(x)
#define FBF_VERSION_STRING                                                                        \
    FBF_STRINGIFY(FBF_VERSION_MAJOR) "." FBF_STRINGIFY(FBF_VERSION_MINOR) "." FBF_STRINGIFY(      \
        FBF_VERSION_PATCH)
/* Single number for compile-time comparisons: major*10000 + minor*100 + patch. */
#define FBF_VERSION_NUMBER (FBF_VERSION_MAJOR * 10000 + FBF_VERSION_MINOR * 100 + FBF_VERSION_PATCH)

/* ABI rules.
 * - The shared library's soname carries the major version, and while the major version is 0 the
 *   minor one too (libfiberfluid.so.0.5 for every 0.5.x): a change of it may break binary
 *   compatibility.
 * - Sized structs grow within one soname; new fields are only appended:
 *   - fbf_body_def and fbf_tool_def carry the size and version of the header their host was
 *     compiled with (struct_size, header_version; fbf_default_body_def and fbf_default_tool_def,
 *     inline below, fill them in through fbf_body_def_init and fbf_tool_def_init): a newer
 *     library gives the fields an older host does not know their defaults, and an older library
 *     refuses a def larger than it knows (FBF_E_INVALID_ARGUMENT; fbf_body_create names both
 *     versions, fbf_body_add_tool the struct_size).
 *   - fbf_timings, fbf_step_stats and fbf_mesh_quality_report: fbf_body_get_timings,
 *     fbf_body_get_stats and fbf_mesh_quality (inline) pass the host's sizeof, and the library
 *     writes no more than that.
 * - Frozen structs: fbf_mesh, fbf_allocator, fbf_mesh_report and fbf_tool_contact (no size
 *   travels with them) change only with the soname.
 * - <fiberfluid/paper.h>'s fbf_paper follows the minor version: its layout may change with it.
 * - Bindings through an FFI call the exported fbf_body_def_init, fbf_tool_def_init and
 *   fbf_body_get_timings_sized (and fbf_body_get_stats_sized, fbf_mesh_quality_sized) with their
 *   own struct sizes; the inline functions are conveniences for C and C++.
 * - Renamed functions keep their old names as aliases until 1.0 ("Old names" at the end). */
#if defined(__cplusplus) || (defined(__STDC_VERSION__) && __STDC_VERSION__ >= 199901L)
#define FBF_INLINE static inline
#elif defined(__GNUC__)
#define FBF_INLINE static __inline__
#elif defined(_MSC_VER)
#define FBF_INLINE static __inline
#else
#define FBF_INLINE static
#endif

#if defined(_WIN32) && defined(FBF_BUILD_SHARED)
#define FBF_EXPORT __declspec(dllexport)
#elif defined(_WIN32) && defined(FBF_USE_SHARED)
#define FBF_EXPORT __declspec(dllimport)
#elif defined(__GNUC__)
#define FBF_EXPORT __attribute__((visibility("default")))
#else
#define FBF_EXPORT
#endif

#ifdef __cplusplus
#define FBF_API extern "C" FBF_EXPORT
#else
#define FBF_API extern FBF_EXPORT
#endif

/* Status of every call. 0 is success, every other value an error. New codes are only appended. */
typedef enum fbf_status {
    FBF_OK = 0,
    FBF_E_INVALID_ARGUMENT, /* NULL pointer, count or index out of range, non-positive constant */
    FBF_E_NOMEM,            /* an allocation failed; nothing leaked, nothing changed */
    FBF_E_BAD_MESH,         /* open, degenerate, repeated or inward-oriented triangles */
    FBF_E_SINGULAR,         /* no solution: too few fixed degrees of freedom (rigid motion) */
    FBF_E_NOT_FINITE,       /* NaN or infinity in an input or a result */
    FBF_E_IO,               /* a file could not be read or written, or does not parse */
    FBF_E_UNSUPPORTED,      /* asked for something this build does not have */
    FBF_E_CANCELLED,        /* the def's progress callback asked to stop; the step rolled back */
    FBF_E_DIVERGED          /* an increment left a shape that is no longer a body (an inverted
                               triangle, a lost volume, a runaway vertex) or the volume Newton
                               failed; the step rolled back (since 0.3.0) */
} fbf_status;

/* Run-time version: FBF_VERSION_NUMBER of the library actually linked. */
FBF_API int fbf_version(void);
/* The same as text, "major.minor.patch" of the library actually linked (since 0.5.0). */
FBF_API const char *fbf_version_string(void);
/* Every message fiberfluid writes (fbf_body_get_last_error, the error buffers of
 * fbf_body_create_ex and fbf_mesh_load_obj) is at most FBF_ERROR_SIZE - 1 bytes: a buffer of
 * FBF_ERROR_SIZE bytes never truncates. A smaller buffer receives the message's first
 * error_size - 1 bytes and a terminating NUL (error_size 0: nothing is written). */
#define FBF_ERROR_SIZE 256
/* A fixed English sentence for a status; never NULL. */
FBF_API const char *fbf_status_string(fbf_status status);

/* Allocator: alloc(size, user) returns NULL on failure; free(NULL, user) must be harmless. */
typedef struct fbf_allocator {
    void *(*alloc)(size_t size, void *user);
    void (*free)(void *ptr, void *user);
    void *user;
} fbf_allocator;

/* =============================================================================================
 * 2. Meshes (0-based): load, save, generators, check, repair. An fbf_mesh owns its arrays;
 * release it with fbf_mesh_free().
 */
typedef struct fbf_mesh {
    int vertex_count;
    double *positions;  /* size 3*vertex_count: x0 y0 z0 x1 ... */
    int triangle_count;
    int *triangles;     /* size 3*triangle_count, counter-clockwise seen from outside */
    fbf_allocator allocator; /* what allocated the arrays (copied from the call that made it) */
} fbf_mesh;

/* fbf_mesh_load_obj reads a Wavefront OBJ file: `v x y z` lines and `f` lines in the forms a, a/b, a//c and a/b/c,
 * negative (relative) indices, polygons fanned into triangles (v0, vi, vi+1); other lines
 * (vn, vt, usemtl, comments, ...) are ignored. Vertices no face uses are kept.
 * Limits: a file that is not an OBJ or never ends (/dev/zero, a FIFO or socket that keeps
 * sending lines, valid ones included) is refused in bounded memory and time: a line longer than
 * FBF_OBJ_MAX_LINE bytes, more than FBF_OBJ_MAX_VERTICES `v` lines, more than
 * FBF_OBJ_MAX_TRIANGLES triangles (after fanning) or more than FBF_OBJ_MAX_BYTES bytes in all
 * fail with FBF_E_IO and a message naming the limit and the line (the last three are new after
 * 0.5.0). At the limits the arrays hold 768 MiB (960 MiB while the last one grows), and a file
 * at the limits is read in some 30 s (one core of a 2020s x86-64: 0.1 GB/s of `v` and `f` lines,
 * 0.7 GB/s of comments and other lines).
 * allocator: NULL for malloc/free. error: NULL or a buffer of error_size bytes that receives a
 * message naming the line of a parse error. On failure *out is left zeroed. */
#define FBF_OBJ_MAX_LINE (1L << 20) /* 1 MiB: a polygon of tens of thousands of corners */
/* 2^24 = 16,777,216 vertices and 2^25 = 33,554,432 triangles (a closed surface has about twice
 * as many triangles as vertices): the largest scans in common use load (Stanford's Lucy, 14.0
 * million vertices and 28.1 million triangles), in 384 MiB of positions and 384 of triangles. */
#define FBF_OBJ_MAX_VERTICES (1L << 24)
#define FBF_OBJ_MAX_TRIANGLES (1L << 25)
/* 8 GiB: a file at both count limits with `%.17g` coordinates, normals, texture coordinates and
 * a/b/c faces is some 6 GB; comments and blank lines beyond that are no mesh. */
#define FBF_OBJ_MAX_BYTES ((long long)1 << 33)
FBF_API fbf_status fbf_mesh_load_obj(const char *path, const fbf_allocator *allocator,
                                     fbf_mesh *out, char *error, size_t error_size);
/* Writes `v` and `f` lines (1-based, as OBJ wants). */
FBF_API fbf_status fbf_mesh_save_obj(const char *path, const fbf_mesh *mesh);
/* Releases the arrays and zeroes the struct. NULL or an already freed mesh is a no-op. */
FBF_API void fbf_mesh_free(fbf_mesh *mesh);

/* Generators (all outward oriented, vertices on a sphere of the given radius about the origin):
 * fbf_mesh_octahedron, fbf_mesh_icosahedron. */
FBF_API fbf_status fbf_mesh_octahedron(double radius, const fbf_allocator *allocator,
                                       fbf_mesh *out);
FBF_API fbf_status fbf_mesh_icosahedron(double radius, const fbf_allocator *allocator,
                                        fbf_mesh *out);
/* The icosahedron subdivided `subdivisions` times (each triangle into four), vertices pushed onto
 * the sphere: 0 -> 12 vertices, 1 -> 42, 2 -> 162, 3 -> 642, 4 -> 2562, 5 -> 10242. */
FBF_API fbf_status fbf_mesh_icosphere(int subdivisions, double radius,
                                      const fbf_allocator *allocator, fbf_mesh *out);

/* A torus about the z axis: the circle of radius major_radius in the plane z = 0 swept by a tube
 * of radius minor_radius (0 < minor_radius < major_radius); segments (>= 3) around the main
 * circle times rings (>= 3) around the tube: segments*rings vertices, 2 segments*rings triangles,
 * closed, outward, genus 1. A concave test object (docs/method.md, "Concave objects"). */
FBF_API fbf_status fbf_mesh_torus(double major_radius, double minor_radius, int segments,
                                  int rings, const fbf_allocator *allocator, fbf_mesh *out);

/* A dome on a flat base (a breast on the chest wall): the base is the disc z = 0 of the given
 * radius, the dome rises to z = height along r = radius cos(phi), z = height sin(phi). segments
 * (>= 3) vertices around, rings (>= 2) bands from the rim to the apex and from the rim to the
 * centre: segments*(2 rings - 1) + 2 vertices and 2 segments (2 rings - 1) triangles
 * (18 and 6 give 200 and 396, the paper's breast size). Base vertices are those with z == 0. */
FBF_API fbf_status fbf_mesh_dome(int segments, int rings, double radius, double height,
                                 const fbf_allocator *allocator, fbf_mesh *out);

/* Mesh check and repair (since 0.5.0). fbf_mesh_report is frozen like fbf_mesh: it changes only
 * with the soname (new fields appended). */
typedef struct fbf_mesh_report {
    int vertex_count, triangle_count;
    int nonfinite_vertices;         /* a coordinate NaN or infinite */
    int bad_indices;                /* triangles naming a vertex outside 0..N-1 */
    int repeated_vertex_triangles;  /* triangles naming one vertex twice */
    int degenerate_triangles;       /* zero area (at most 1e-12 of the bounding box diagonal
                                       squared; triangles with a non-finite corner are not) */
    int duplicate_triangles;        /* the same three vertices as an earlier triangle (any order) */
    int unused_vertices;            /* no triangle names them */
    int coincident_vertices;        /* used vertices within merge_tolerance of an earlier used
                                       vertex, joined transitively: what merging them removes */
    int boundary_edges;             /* edges of one triangle: the surface has holes */
    int nonmanifold_edges;          /* edges of more than two triangles */
    int misoriented_edges;          /* edges whose two triangles traverse them the same way */
    int components;                 /* connected pieces (by shared edges) */
    double volume;                  /* signed enclosed volume (divergence theorem); < 0: inward
                                       (of an open surface: from the first triangle's vertex) */
    int first_problem_triangle, first_problem_vertex; /* -1 if none, for messages */
    char message[FBF_ERROR_SIZE];   /* the first problem as a sentence; "" for FBF_OK. Also what
                                       fbf_body_create refuses beyond the counts: fewer than 4
                                       vertices or triangles, vertices closer than 1e-10 of the
                                       extent, an extent outside 1e-50..1e50, volume <= 0 */
} fbf_mesh_report;
/* Every problem of the mesh, counted (not only the first). The edge counts, duplicates,
 * components and volume are over the triangles naming three distinct vertices in range, each
 * set of three vertices once; the volume leaves out triangles with a non-finite corner.
 * merge_tolerance: finite, >= 0, the distance at or under which two vertices count as
 * coincident (0: exactly equal). Returns FBF_OK when nothing is counted and fbf_body_create
 * accepts the mesh, else FBF_E_BAD_MESH (the report says why); FBF_E_INVALID_ARGUMENT for NULLs,
 * negative counts, counts above INT_MAX / 3, NULL arrays with a nonzero count or a bad tolerance
 * and FBF_E_NOMEM (for these two the report, if not NULL, is zeroed but for the counts, with
 * first problems -1 and a message). Scratch memory comes from mesh->allocator (malloc/free when
 * it is unset). O(F log F + N log N). */
FBF_API fbf_status fbf_mesh_check(const fbf_mesh *mesh, double merge_tolerance,
                                  fbf_mesh_report *report);
/* A repaired copy: triangles with an index out of range dropped, vertices within
 * merge_tolerance merged (transitively, into the lowest-numbered one, which keeps its
 * position; triangles that then repeat a vertex or another's vertices dropped), unused vertices
 * dropped (the others keep their order), faces oriented consistently per component (across the
 * edges of exactly two triangles) and outward (a component of negative volume flipped whole;
 * a cavity shell comes out outward too). *after (NULL: not wanted): the check of the result
 * (what could not be repaired, such as holes, non-manifold edges, NaN, degenerate triangles).
 * allocator NULL: malloc/free. Returns the status of the check of the result; *out is valid
 * (free with fbf_mesh_free) whenever the status is FBF_OK or FBF_E_BAD_MESH, zeroed otherwise. */
FBF_API fbf_status fbf_mesh_repair(const fbf_mesh *mesh, double merge_tolerance,
                                   const fbf_allocator *allocator, fbf_mesh *out,
                                   fbf_mesh_report *after);

/* Mesh quality (new after 0.5.0): what fbf_body_create accepts but a step may find hard, as
 * warnings. fbf_mesh_check and fbf_mesh_repair neither count nor change them: a mesh with
 * slivers and creases checks FBF_OK, and a repair leaves them as they are.
 * Measured: the sound triangles, those fbf_mesh_check counts nothing against (three distinct
 * vertices in range, finite corners, area above its degenerate limit, the first of duplicates),
 * and the edges of exactly two sound triangles that run it opposite ways.
 * - A sliver is a triangle whose radius ratio rho = 2 r / R (r the inscribed, R the
 *   circumscribed circle's radius; 4 |2A|^2 / ((a + b + c) a b c) for sides a, b, c and area A;
 *   1 for the equilateral triangle, 0 for a degenerate one) is below FBF_SLIVER_RADIUS_RATIO:
 *   a needle of apex angle t has rho ~ 2 t (0.1: t < 2.9 degrees), a cap of two angles p has
 *   rho ~ 2 p^2 (0.1: p < 12.8 degrees, its third angle above 154 degrees).
 * - A crease is an edge whose two triangles' unit normals make more than FBF_CREASE_ANGLE
 *   degrees (60: the surface turns through more than 60 degrees across it);
 * - a fold-back is a crease of more than FBF_FOLD_BACK_ANGLE degrees (normals' dot below -0.5):
 *   the surface is near-folded onto itself at rest. Fold-backs are counted in creases too. */
#define FBF_SLIVER_RADIUS_RATIO 0.1
#define FBF_CREASE_ANGLE 60.0
#define FBF_FOLD_BACK_ANGLE 120.0
typedef struct fbf_mesh_quality_report {
    int measured_triangles;     /* sound triangles */
    int slivers;                /* of those, radius ratio below FBF_SLIVER_RADIUS_RATIO */
    int worst_triangle;         /* the one of the lowest radius ratio (the lowest index of
                                   equals); -1 when none is measured */
    double worst_radius_ratio;  /* its radius ratio; 1 when none */
    double worst_triangle_area; /* its area; 0 when none */
    double median_area;         /* of the measured triangles (the mean of the two middle ones for
                                   an even count): the scale of a sliver's area; 0 when none */
    int measured_edges;         /* edges of two sound triangles that run it opposite ways */
    int creases;                /* of those, normals more than FBF_CREASE_ANGLE degrees apart */
    int fold_backs;             /* of those, more than FBF_FOLD_BACK_ANGLE degrees apart */
    int worst_edge[2];          /* the measured edge of the largest angle (the first of equals,
                                   by vertices), its vertices lower first; -1 -1 when none */
    int worst_edge_triangles[2]; /* its two triangles, lower first; -1 -1 when none */
    double worst_edge_angle;    /* its angle between the normals, degrees (0..180); 0 when none */
    char message[FBF_ERROR_SIZE]; /* the warnings as a sentence ("" when there are none), or
                                     what was wrong with the call */
    /* New fields go here, at the end (written only up to the caller's size). */
} fbf_mesh_quality_report;
/* The quality of the mesh into out: writes min(size, sizeof the library's report) bytes and
 * zeroes the rest of a larger size (fields a newer header has and this library lacks), as the
 * timings; size is the caller's sizeof(fbf_mesh_quality_report). Returns FBF_OK whatever the
 * warnings (they are not errors); FBF_E_INVALID_ARGUMENT for a NULL out or size 0 (nothing
 * written) and for the mesh arguments fbf_mesh_check refuses, FBF_E_NOMEM (both with the counts
 * zeroed, worst indices -1 and a message). Scratch memory from mesh->allocator (malloc/free when
 * unset). O(F log F + N). */
FBF_API fbf_status fbf_mesh_quality_sized(const fbf_mesh *mesh, fbf_mesh_quality_report *out,
                                          size_t size);
FBF_INLINE fbf_status fbf_mesh_quality(const fbf_mesh *mesh, fbf_mesh_quality_report *out)
{
    return fbf_mesh_quality_sized(mesh, out, sizeof *out);
}

/* =============================================================================================
 * 3. Bodies: the def (and the enums and laws it names), create, clone, destroy, errors.
 */
typedef struct fbf_body fbf_body; /* opaque */

/* Whether the matrix follows the shape (fbf_body_def.mode). */
typedef enum fbf_mode {
    FBF_MODE_LINEAR,   /* matrix from the rest shape, factored once; each step back-substitutes */
    FBF_MODE_NONLINEAR /* matrix rebuilt from the current shape and refactored every increment */
} fbf_mode;

/* How the system is solved. All give the same displacements and pressure (to rounding). */
typedef enum fbf_solver {
    FBF_SOLVER_AUTO = 0, /* BLOCK; SPARSE when fibers are left out (cutoff, culling) and the build
                            has SuiteSparse */
    FBF_SOLVER_DENSE_LU, /* the paper's dense (3N+1)^2 system, in-place LU (fbf_lu_decompose) */
    FBF_SOLVER_BLOCK,    /* P eliminated: dense Cholesky of each K_d (one when all are equal) */
    FBF_SOLVER_SPARSE,   /* P eliminated: CHOLMOD supernodal Cholesky of each K_d */
    FBF_SOLVER_SPARSE_LU /* the paper's system in sparse form, KLU */
} fbf_solver;

/* What the body is made of (since 0.6.0; README "Two models", docs/method.md "The elastic
 * model"). */
typedef enum fbf_model {
    FBF_MODEL_FIBERS = 0, /* the paper's: elastic fibers between every pair of vertices around an
                             incompressible fluid (Eq. 1-7); young[] and surface_tension */
    FBF_MODEL_ELASTIC = 1 /* a homogeneous, isotropic, linearly elastic solid by boundary
                             elements on the same surface: elastic_modulus and poisson_ratio,
                             surface_tension as a membrane on it. Linear mode, DENSE_LU (AUTO
                             picks it); its stiffness (216 N^2 bytes while made, 144 N^2
                             after: K and the factor) is made at create, shared by clones. It
                             resists no rigid motion: the fixes must hold the rotations too
                             (else FBF_E_SINGULAR), and a rigid motion of the supports moves it
                             rigidly (to rounding under FBF_VOLUME_PAPER, linear elasticity's
                             incompressibility; the default exact volume adds its second-order
                             correction). Validated against FEM: docs/validation.md */
} fbf_model;

/* How a fixed degree of freedom is imposed. */
typedef enum fbf_bc {
    FBF_BC_PENALTY = 0, /* the paper: its diagonal becomes fixed_stiffness (10^9, absolute, so a
                           body written in other units moves differently); it moves B/10^9 */
    FBF_BC_ELIMINATE    /* exact (the default since 0.3.0): its row and column leave the system;
                           it moves exactly as told, in any units */
} fbf_bc;

/* How the fluid keeps its volume (since 0.3.0). */
typedef enum fbf_volume {
    FBF_VOLUME_EXACT = 0, /* after each increment, Newton on the true enclosed volume along the
                             displacement a uniform pressure causes (K^-1 S) until
                             |V - V_target| <= 1e-12 V_target: the fluid is incompressible */
    FBF_VOLUME_PAPER      /* the paper's linearised row S . u = dV alone (Eq. 5): first order in
                             nonlinear mode, and linear mode's rest-shape row lets it drift */
} fbf_volume;

/* How an increment follows the load (since 0.3.0). */
typedef enum fbf_stepping {
    FBF_STEPPING_MIDPOINT = 0, /* second order: a predictor on the current shape, then the
                                  corrector with S, h (and, nonlinear, the matrix) of the shape
                                  half-way along the predictor. Linear mode (since issue 20):
                                  the loads' S, h are the rest shape's, as the stiffness is, so
                                  the shape at a load does not depend on the path or the
                                  increments and removing every load gives back the rest shape
                                  (docs/method.md, "Linear mode is reversible") */
    FBF_STEPPING_EULER         /* the paper's: one solve on the current shape (first order);
                                  linear mode's loads on the current shape: path dependent */
} fbf_stepping;

/* Young's modulus of one fiber as a function of its strain (nonlinear mode).
 * young0: the def's Y_d for the direction being assembled; strain: (length - rest) / rest of the
 * fiber in the current shape; user: the def's young_law_user. Must return a finite value > 0. */
typedef double (*fbf_young_law)(double young0, double strain, void *user);

/* fbf_body_def.refactor_iterations by default: above what a factorization of an organ-sized
 * mesh costs in CG iterations, and well above the few a drag's increment needs (README,
 * "Interactive rates"; `make bench`, section "interactive"). */
#define FBF_DEFAULT_REFACTOR_ITERATIONS 30
/* fbf_body_def.column_cache_bytes by default: 64 MiB (some 90 vertices' columns at N = 10,242;
 * since issue 22 the tools' contact vertices are beyond it, not in it). */
#define FBF_DEFAULT_COLUMN_CACHE_BYTES ((size_t)64 << 20)

/* What fbf_body_create makes a body of: the mesh, the material and the options. Start from
 * fbf_default_body_def(); the default of each field is in its comment. */
typedef struct fbf_body_def {
    size_t struct_size;        /* sizeof(fbf_body_def) in the host's header: leave it alone */
    int header_version;        /* FBF_VERSION_NUMBER of the host's header: leave it alone */
    int vertex_count;          /* >= 4 */
    const double *positions;   /* size 3*vertex_count, copied at create */
    int triangle_count;        /* >= 4 */
    const int *triangles;      /* size 3*triangle_count, 0-based, counter-clockwise from outside */
    double young[3];           /* Y_x, Y_y, Y_z of the bulk fibers (Eq. 6), > 0; default 1 */
    double surface_tension;    /* gamma of the surface fibers (Eq. 7), >= 0; default 0 */
    double density;            /* rho of the fluid, >= 0; default 1 */
    fbf_mode mode;             /* default FBF_MODE_LINEAR */
    const fbf_allocator *allocator; /* NULL: malloc/free; pointed-to struct must outlive the body */
    /* Nonlinear mode only: NULL keeps Y constant. fbf_young_exponential is built in. */
    fbf_young_law young_law;
    void *young_law_user;      /* passed to young_law; for fbf_young_exponential a double *alpha */
    double fixed_stiffness;    /* diagonal given to a fixed degree of freedom; default 1e9 (paper) */
    fbf_solver solver;         /* default FBF_SOLVER_AUTO */
    fbf_bc bc;                 /* default FBF_BC_ELIMINATE (since 0.3.0; before, PENALTY) */
    double fiber_cutoff;       /* > 0: bulk fibers longer than this at rest are left out and Eq. 6's
                                  N-1 becomes each fiber's mean connection count; 0 (default): none */
    int cull_concave;          /* nonzero: drop the fibers that leave a concave object (an
                                  outward test and a segment-triangle test: docs/method.md,
                                  "Concave objects"); 0 (default): every fiber (convex) */
    int recull_each_step;      /* nonlinear mode with cull_concave: cull again from the current
                                  shape every increment, so a fold that closes drops its fibers */
    /* Since 0.2.0. */
    int max_increments;        /* fbf_body_step refuses more increments (FBF_E_INVALID_ARGUMENT);
                                  default 1000000 */
    /* NULL, or called after each increment of fbf_body_step with the increments done and asked
     * for; a nonzero return stops the step: it rolls back and returns FBF_E_CANCELLED. It must
     * not call fbf_ functions on this body. */
    int (*progress)(int done, int total, void *user);
    void *progress_user;       /* passed to progress */
    /* Since 0.3.0. */
    fbf_volume volume;         /* default FBF_VOLUME_EXACT */
    fbf_stepping stepping;     /* default FBF_STEPPING_MIDPOINT */
    /* > 0: adaptive increments. Each increment's error estimate (the largest |corrector -
     * predictor| over the vertices, divided by the rest shape's bounding-box diagonal) must be
     * <= tolerance, else the increment is taken again at half the size; so is an increment that
     * diverges. The step starts at the size `increments` asks for, grows back to it after easy
     * increments, and fails with FBF_E_DIVERGED when max_increments attempts do not reach the
     * end. Under EULER stepping the corrector is computed for the estimate only. 0 (default):
     * exactly the increments asked for. */
    double tolerance;
    /* An increment that moves a vertex by more than this fraction of the rest shape's bounding-
     * box diagonal fails with FBF_E_DIVERGED (> 0, INFINITY for no limit); default 1. */
    double max_increment_displacement;
    /* Since 0.4.0. */
    /* Nonlinear mode: each increment's current-shape system is solved by conjugate gradients
     * preconditioned by the factor in hand (to a relative residual of 1e-10 in the factor's
     * norm), and refactored only when a solve needs more than this many iterations (or breaks
     * down), or when the host calls fbf_body_refactor. 0: refactor every increment (0.3.0's
     * way). Default FBF_DEFAULT_REFACTOR_ITERATIONS. Only with FBF_SOLVER_BLOCK: with tools,
     * SPARSE and the whole-system solvers (DENSE_LU, SPARSE_LU) every increment refactors. In
     * linear mode, fixes made since the factorization are constraints on it (no factorization;
     * a freed fix, more than 48 new axes, FBF_BC_PENALTY, or a body that has or had tools
     * refactor). */
    int refactor_iterations;
    /* Linear mode: bytes the factor's response columns of loaded vertices may hold (72 N bytes
     * per vertex, least recently used evicted first; at least one vertex's are always kept). A
     * step whose loads change on only a few vertices (a drag: forces, no change of
     * acceleration, supports, tools or fixes; the prescribed motion of fixes held as rows, such
     * as grabs', may change) is the combination of those vertices' columns, O(N) instead of a
     * solve. Since 0.7.0 (issue 22) the tools' contact keeps its own columns beyond this cap:
     * those of its candidate vertices whose columns were solved and of the vertices it pushes,
     * held while they are, so a press with k active vertices needs about k * 72 N bytes more
     * (100 vertices at N = 10,242: 74 MB) and solves each vertex's columns once per factor;
     * they return under the cap when the tool leaves. Default FBF_DEFAULT_COLUMN_CACHE_BYTES. */
    size_t column_cache_bytes;
    /* Since 0.6.0. */
    fbf_model model;           /* default FBF_MODEL_FIBERS */
    /* FBF_MODEL_ELASTIC: Young's modulus E of the solid (> 0, in the units of young[]); default
     * 1. young[] is not read. */
    double elastic_modulus;
    /* FBF_MODEL_ELASTIC: Poisson's ratio; default 0.5, the only value accepted: soft tissue is
     * nearly incompressible, and at 0.5 gravity is exactly the hydrostatic surface pressure the
     * library applies and the volume is kept as in the fiber model (docs/method.md). */
    double poisson_ratio;
    /* New fields go here, at the end (see "ABI rules" above). */
} fbf_body_def;

/* Y = young0 * exp(alpha * strain), alpha = *(const double *)user (soft-tissue exponential law). */
FBF_API double fbf_young_exponential(double young0, double strain, void *user);

/* Fills the first `size` bytes of *def with the defaults documented per field above and records
 * size and header_version (FBF_VERSION_NUMBER of the caller's header) in it. size: the caller's
 * sizeof(fbf_body_def), at least offsetof(fbf_body_def, vertex_count) + sizeof(int). A size
 * larger than this library's fbf_body_def (a newer header) fills what the library knows, still
 * records size and version, and returns FBF_E_INVALID_ARGUMENT; fbf_body_create then refuses the
 * def with a message naming both versions. */
FBF_API fbf_status fbf_body_def_init(fbf_body_def *def, size_t size, int header_version);

/* The defaults, with this header's size and version. Always start from this. */
FBF_INLINE fbf_body_def fbf_default_body_def(void)
{
    fbf_body_def def;
    (void)fbf_body_def_init(&def, sizeof def, FBF_VERSION_NUMBER);
    return def;
}

/* Validates the def and makes a body at rest. On failure *out is NULL and, when error is not
 * NULL, error[0..error_size-1] receives a message naming the bad vertex, face or edge. */
FBF_API fbf_status fbf_body_create(const fbf_body_def *def, fbf_body **out);
FBF_API fbf_status fbf_body_create_ex(const fbf_body_def *def, fbf_body **out, char *error,
                                      size_t error_size);
/* A body from a host's float positions and uint32 triangles, as engines hold them (since 0.8.0):
 * the def as for fbf_body_create_ex, with def->positions and def->triangles NULL (else
 * FBF_E_INVALID_ARGUMENT) and def->vertex_count, def->triangle_count counting the input.
 * Vertex i is xyz[0..2] at (const char *)xyz + i * vertex_stride, triangle t the three indices at
 * (const char *)triangles + t * triangle_stride; strides in bytes, at least 12 (packed) and a
 * multiple of 4 (an interleaved vertex buffer: pass its vertex size, e.g. 32 for position,
 * normal, uv; 0 is refused, not read as "packed"), both arrays aligned for their type.
 * The host copies nothing: create reads the input once, into double/int arrays through the def's
 * allocator, validates them as fbf_body_create_ex validates its arrays and builds the body from
 * them, then frees them (nothing of the input is kept or read after the call). float to double
 * is exact, so the body equals the one fbf_body_create_ex makes of the same values as doubles,
 * bit for bit. Errors as fbf_body_create_ex's, and: a NaN or infinite coordinate
 * FBF_E_NOT_FINITE naming the vertex, an index >= vertex_count (those above INT_MAX included)
 * FBF_E_BAD_MESH naming the triangle, a NULL array, a bad stride or alignment
 * FBF_E_INVALID_ARGUMENT. On failure *out is NULL. */
FBF_API fbf_status fbf_body_create_from_float(const fbf_body_def *def, const float *xyz,
                                              size_t vertex_stride, const uint32_t *triangles,
                                              size_t triangle_stride, fbf_body **out, char *error,
                                              size_t error_size);
/* NULL is a no-op. */
FBF_API void fbf_body_destroy(fbf_body *body);

/* A second body of the same model (since 0.4.0): mesh, fibers (culling, cutoff), material as
 * set now, def options and fixes, in the same state (shape, pressure, loads applied and their
 * targets, reactions). It shares the original's model (the rest shape, triangles, kept fibers
 * and what is derived from them: read-only, reference-counted), so it neither validates the
 * mesh nor culls again. With FBF_SOLVER_BLOCK (the dense default) it shares
 * the factor in hand, read-only and reference-counted: ten copies of an organ hold one factor,
 * copies may step on different threads, and a copy that must factor again (nonlinear mode, a
 * freed fix) makes a factor of its own. The other solvers' copies factor at their first step.
 * The response columns (column_cache_bytes) are each copy's own. A copy that shares the factor
 * steps exactly (bit for bit) as its original would; one with a factor of its own agrees with
 * it to the solver's rounding (and, in nonlinear mode, the CG tolerance). A body with tools,
 * or with a removed tool's contact forces still to be released by the next step, is refused
 * (FBF_E_UNSUPPORTED: remove them, step). On failure *copy is NULL and the body is unchanged. */
FBF_API fbf_status fbf_body_clone(fbf_body *body, fbf_body **copy);
/* Message about the last failed call on this body ("" after a success). Never NULL. */
FBF_API const char *fbf_body_get_last_error(const fbf_body *body);

/* =============================================================================================
 * 4. Boundary conditions and loads: fixes, forces, accelerations, displacements, the
 * target volume, the material between steps. The loads are targets, reached over the
 * next fbf_body_step.
 */
/* Axis bits for fbf_body_fix. */
#define FBF_AXIS_X 1u
#define FBF_AXIS_Y 2u
#define FBF_AXIS_Z 4u
#define FBF_AXIS_ALL 7u

/* Vertex selections by words: the grammar of the command line's --fix and --force, for hosts
 * that take a selection from a user (the Python package's Body.select). spec is
 * TERM[&TERM...][:AXES], at most 4 terms, all of which must hold:
 *   x<V, y>V, z>V ...  the coordinate strictly below or above V; x<=V, z>=V ... or equal;
 *   top, top=F         within the fraction F (default 0.05) of the extent along up_axis below the
 *                      highest vertex (>= hi - F (hi - lo)); bottom, bottom=F above the lowest;
 *   index:I,J,K-L      0-based vertex numbers and inclusive ranges;
 *   nearest:X,Y,Z      the one vertex nearest the point (the first of equals);
 *   all                every vertex;
 * and AXES, after the last ':', letters of xyz (the FBF_AXIS_* bits into *axes; FBF_AXIS_ALL
 * without a suffix). Numbers are decimal (digits, sign, '.', exponent; no spaces, hex, inf or
 * nan), read the same whatever the process's LC_NUMERIC, and must be finite. No empty term
 * ("z>1&", "&&"); an index range runs upwards (5-3 is refused).
 * positions: vertex_count xyz triples (the rest shape for the command line); mark: vertex_count
 * bytes, set to 1 for the vertices selected and 0 for the others; *count (may be NULL) their
 * number (0 is not an error: the caller decides). With positions and mark both NULL only the
 * grammar is checked (vertex_count and up_axis ignored, index ranges not checked). axes NULL
 * refuses a suffix ("no axes suffix here"). Returns FBF_OK, FBF_E_INVALID_ARGUMENT (a NULL
 * spec, a bad term, an index out of range, vertex_count < 1, up_axis not 0..2, one of positions
 * and mark NULL, vertex_count > INT_MAX / 3) or FBF_E_NOT_FINITE (a position), with a message in error (error_size bytes,
 * at most FBF_ERROR_SIZE needed; may be NULL) and mark all 0 (when the arguments are valid). Allocates nothing. O(N) per term. */
FBF_API fbf_status fbf_select_vertices(const char *spec, int vertex_count, const double *positions,
                                       int up_axis, unsigned char *mark, int *count,
                                       unsigned *axes, char *error, size_t error_size);

/* Fixes (axes bits set) or frees (axes = 0) each direction of a vertex. Refactors at next step.
 * A newly fixed axis holds the vertex where it is now; a freed axis drops its prescribed
 * displacement (fbf_body_set_displacement). */
FBF_API fbf_status fbf_body_fix(fbf_body *body, int vertex, unsigned axes);
/* Target acceleration of the fluid (gravity), reached over the next fbf_body_step. */
FBF_API fbf_status fbf_body_set_acceleration(fbf_body *body, const double a[3]);
/* Target contact force on a vertex, reached over the next fbf_body_step. */
FBF_API fbf_status fbf_body_set_force(fbf_body *body, int vertex, const double f[3]);
/* Target displacement (from the rest position) of a vertex's fixed axes: a moving support,
 * reached over the next fbf_body_step. Components on axes that are not fixed must be 0. All three
 * are set: to keep a held axis where it is, pass its current displacement
 * (fbf_body_get_displacements). */
FBF_API fbf_status fbf_body_set_displacement(fbf_body *body, int vertex, const double d[3]);
/* Target enclosed volume (> 0, finite): an injection, an oedema, a drained cyst; reached over the
 * next fbf_body_step like the other loads. Under FBF_VOLUME_PAPER only the linearised row moves
 * toward it (S . u = dV), so it is reached to first order. fbf_body_reset returns the target to
 * the rest volume. */
FBF_API fbf_status fbf_body_set_volume(fbf_body *body, double volume);
/* Since 0.4.0: the material between steps, and batches of fixes and forces. A failed call
 * changes nothing. The material setters take effect at the next fbf_body_step, which is
 * incremental (it moves the shape by what the loads change): the shape reached so far stays,
 * and the new constants act on the load changes that follow (a material that stiffens under a
 * constant load keeps its shape). fbf_body_reset keeps the constants set. */
/* Y_x, Y_y, Y_z of the bulk fibers (Eq. 6), each finite and > 0, as the def's young. Linear
 * mode factors the rest shape's matrix again at the next step (one factorization; the reactions
 * of the steps before keep the old matrix, as before a fix); nonlinear mode builds each
 * increment's matrix anyway: no extra cost. Values equal to the current ones change nothing. */
FBF_API fbf_status fbf_body_set_young(fbf_body *body, const double young[3]);
/* gamma of the surface fibers (Eq. 7), finite and >= 0; costs what fbf_body_set_young does. */
FBF_API fbf_status fbf_body_set_surface_tension(fbf_body *body, double gamma);
/* rho of the fluid, finite and >= 0: a target like the loads, no factorization. The hydrostatic
 * load is rho h(a) (Eq. 4); over the next step the applied density moves to this one along
 * with the applied acceleration to its target (both in equal parts per increment), so that
 * after the step the load is the new rho h(a). */
FBF_API fbf_status fbf_body_set_density(fbf_body *body, double density);
/* fbf_body_set_force(body, vertices[k], forces + 3k) for k in 0..count-1 (count >= 0; the arrays
 * may be NULL when it is 0), in order: a vertex listed twice takes its last force. Every entry
 * is checked first (its vertex in range, its force finite): on an error nothing changes and the
 * message names the first bad entry and its vertex. */
FBF_API fbf_status fbf_body_set_forces(fbf_body *body, int count, const int *vertices,
                                       const double *forces);
/* Every vertex's target force to 0: the applied forces are released over the next step. */
FBF_API fbf_status fbf_body_clear_forces(fbf_body *body);
/* fbf_body_fix(body, vertices[k], axes) for k in 0..count-1, every entry checked first as in
 * fbf_body_set_forces; costs what one fix does (one factorization at the next step when the
 * fixed set changes). */
FBF_API fbf_status fbf_body_fix_many(fbf_body *body, int count, const int *vertices,
                                     unsigned axes);

/* Grabs (new after 0.5.0; README "Grabbing a patch"): a patch of the surface held and moved, as
 * a grasper or a mouse holds tissue (a point load on a membrane is singular). A grab holds on
 * all three axes every vertex within `radius` of `point` (the Euclidean distance from the
 * vertices' positions now: a radius beyond the body's thickness takes the far side too) except
 * those already fixed on some axis (fbf_body_fix) or held by another grab, which stay as they
 * are held; each with a weight w of its distance r:
 *   FBF_GRAB_SMOOTH  w = (1 - (r/radius)^2)^2, 1 at the point and falling smoothly to 0 at the
 *                    radius. Every vertex with r < radius is held, so those near the rim (w near
 *                    0) stay nearly where they were: the patch stretches between its centre and
 *                    its rim (by up to 1.54 |d| / radius, w's steepest slope), and a displacement
 *                    beyond about the radius carries its centre past the rim and turns its own
 *                    triangles over (the step refuses it with FBF_E_DIVERGED: on liver2, linear,
 *                    at 1.2 radius; take a radius of at least |d|).
 *   FBF_GRAB_RIGID   w = 1: the patch moves as one piece, as forceps hold it; no such limit.
 * Vertex i is prescribed its position at the grab plus w_i times the grab's displacement d
 * (fbf_body_move_grab; 0 until then), a target reached over the next fbf_body_step as
 * fbf_body_set_displacement's. The vertices are fixed while held (fbf_body_get_fixed_axes gives
 * FBF_AXIS_ALL; their reactions count from the grab): fbf_body_fix, fbf_body_fix_many and
 * fbf_body_set_displacement refuse them. Cost: in linear mode the grabs' vertices are rows on
 * the factor in hand (up to 128 vertices over all grabs, besides the 48 axes of the host's new
 * fixes: README "Interactive rates"): no factorization at the grab, its moves or its release;
 * the step after the grab solves each vertex's response columns once (one solve of the factor
 * each), and a frame whose loads change only by the grabs' motion and forces on a few vertices
 * is a combination of columns. With more vertices, tools, FBF_BC_PENALTY, in nonlinear mode,
 * or before the body's first factorization (the first step then factors them in with the
 * fixes), the grab and its release change the fixed set as fixes do (a factorization at the
 * next step). fbf_body_clone copies the grabs (with their ids); fbf_body_reset keeps them,
 * holding their vertices at their rest positions with d = 0; a failed step leaves them. */
typedef enum fbf_grab_falloff {
    FBF_GRAB_SMOOTH = 0, /* w = (1 - (r/radius)^2)^2 */
    FBF_GRAB_RIGID       /* w = 1 */
} fbf_grab_falloff;
/* A grab at point (3 finite doubles, body coordinates) of radius (finite, > 0) with the smooth
 * falloff: fbf_body_grab_ex(body, point, radius, FBF_GRAB_SMOOTH, id). *id receives its number
 * (>= 0), valid until its release (a later grab may reuse it). No vertex within the radius
 * that it may hold: FBF_E_INVALID_ARGUMENT with a message naming the nearest vertex. */
FBF_API fbf_status fbf_body_grab(fbf_body *body, const double point[3], double radius, int *id);
FBF_API fbf_status fbf_body_grab_ex(fbf_body *body, const double point[3], double radius,
                                    fbf_grab_falloff falloff, int *id);
/* The grab's target displacement d (3 finite doubles, from where the patch was at the grab),
 * reached over the next fbf_body_step; the last call before a step counts. */
FBF_API fbf_status fbf_body_move_grab(fbf_body *body, int id, const double displacement[3]);
/* Frees the grab's vertices, and the force it exerts is released over the next step, as a
 * removed tool's: each vertex's support force becomes an applied force that the next
 * fbf_body_step takes to the host's target force, so the body springs back (in linear mode to
 * where it was before the grab, to rounding). (fbf_body_fix(v, 0) on a vertex keeps what its
 * axes carried, and the body stays where it is.) The id is free after. */
FBF_API fbf_status fbf_body_release_grab(fbf_body *body, int id);
/* force[3]: the force the grab exerts on the body now, counted from the grab: minus the sum of
 * its vertices' reactions (fbf_body_get_reactions), along d for a drag. Cost: the first call
 * after a change of the state (a step, reset, fix, grab, setter) O(N) in linear mode (the sum of
 * the patch's stiffness rows, made on the first call after each factorization: O(patch N)),
 * O(patch) in nonlinear mode; it fills a cache of the body (see the threads above), so that
 * further calls until the next change cost a copy of three doubles and return the same bits.
 * Refused from the body's callbacks, as fbf_body_get_reactions. */
FBF_API fbf_status fbf_body_get_grab_force(const fbf_body *body, int id, double force[3]);
/* The vertices the grab holds (0-based, ascending) and their weights: *count receives how many,
 * and the first min(count, capacity) go to vertices and weights (either may be NULL; capacity 0
 * asks for the count only). */
FBF_API fbf_status fbf_body_get_grab_vertices(const fbf_body *body, int id, int capacity,
                                              int *vertices, double *weights, int *count);

/* =============================================================================================
 * 5. Stepping.
 */
/* Moves the loads from what has been applied to the targets in `increments` equal increments
 * (1 .. the def's max_increments; with a tolerance, the starting size), each one solved on the
 * current shape (docs/method.md, "Loading in steps") by the def's stepping and volume schemes.
 * After each increment the def's progress callback, if any, may cancel the step. A failed or
 * cancelled step leaves the body as it was, bit for bit, its factor included: the steps after
 * it are those of a body that never tried it (a step that factors holds the factor it started
 * with until it ends: two factors at its peak); an accumulated quantity that is no longer finite
 * (pressure, positions, applied loads) fails it with FBF_E_NOT_FINITE; an increment that inverts
 * a triangle, collapses the volume, moves a vertex further than max_increment_displacement
 * allows, or whose volume Newton does not converge fails it with FBF_E_DIVERGED (without a
 * tolerance; with one, the increment is halved first). A triangle is inverted
 * when its normal turned by 90 degrees or more within the increment, unless it was a sliver at
 * rest (height under 5 % of its longest edge), or when it and a neighbour, neither a sliver at
 * rest, folded through each other (their bending angle, tracked since rest, past 180 degrees by
 * more than the angle at which the lower rest height reaches 5 % of the shared edge past the
 * other's plane: ~3 degrees for equilateral triangles); creases and slivers near-folded at rest
 * are not folds
 * (docs/method.md, "What ends a step"). */
FBF_API fbf_status fbf_body_step(fbf_body *body, int increments);
/* Back to the rest shape with no load applied and no targets (fixes are kept). */
FBF_API fbf_status fbf_body_reset(fbf_body *body);

/* =============================================================================================
 * 6. Rigid tools (since 0.3.0; README "Rigid tools"): convex shapes with a pose that the body may
 * not enter and that may only push (unilateral contact, frictionless or sticking, solved exactly
 * per increment by an active set on the contact compliance W = C H C^T). An axis no fixed
 * vertex holds is accepted while the body has tools: they must hold it (else FBF_E_SINGULAR).
 * libccd (hulls, support functions) allocates with its own realloc, outside the body's
 * allocator.
 */
typedef enum fbf_tool_shape {
    FBF_TOOL_PLANE,    /* the solid half-space z <= 0 of the tool's frame */
    FBF_TOOL_BOX,      /* |x_d| <= half_extents[d] */
    FBF_TOOL_SPHERE,   /* |x| <= radius */
    FBF_TOOL_CAPSULE,  /* within radius of the segment |z| <= half_length on the z axis */
    FBF_TOOL_CYLINDER, /* x^2 + y^2 <= radius^2, |z| <= half_length */
    FBF_TOOL_HULL,     /* the convex hull of points (libccd GJK + EPA) */
    FBF_TOOL_SUPPORT   /* the host's support function (libccd GJK + EPA) */
} fbf_tool_shape;

/* What a tool does along its surface (fbf_tool_def.friction). */
typedef enum fbf_friction {
    FBF_FRICTION_NONE, /* frictionless: the tool pushes along its normal only */
    FBF_FRICTION_STICK /* sticking: a vertex the tool pushes keeps its point of the tool (from the
                          increment after it touched) until the push would pull */
} fbf_friction;

/* The point of the shape farthest along dir (tool frame); must be finite. Called by the steps,
 * and six times by fbf_body_add_tool (along +-x, +-y, +-z) to measure the shape's size, which
 * scales the tolerances of libccd's queries (since 0.5.0). dir need not be a unit vector. */
typedef void (*fbf_support_fn)(const double dir[3], double out[3], void *user);

/* A rigid tool for fbf_body_add_tool: its shape, sizes, pose and friction. Start from
 * fbf_default_tool_def(). */
typedef struct fbf_tool_def {
    size_t struct_size;        /* as fbf_body_def's: leave it alone */
    int header_version;
    fbf_tool_shape shape;      /* default FBF_TOOL_PLANE */
    double half_extents[3];    /* BOX, > 0 */
    double radius;             /* SPHERE, CAPSULE, CYLINDER, > 0 */
    double half_length;        /* CAPSULE, CYLINDER: along the tool's z, > 0 */
    const double *points;      /* HULL: 3 * point_count, tool frame, copied at add */
    int point_count;           /* HULL: >= 4, not all in one plane */
    fbf_support_fn support;    /* SUPPORT */
    double center[3];          /* SUPPORT: a point inside the shape (tool frame) */
    void *support_user;        /* passed to support */
    double position[3];        /* the tool frame's origin in body coordinates */
    double rotation[4];        /* unit quaternion x, y, z, w (libccd's order); default 0 0 0 1 */
    fbf_friction friction;     /* default FBF_FRICTION_NONE */
} fbf_tool_def;

/* What a tool does to the body after the last step. */
typedef struct fbf_tool_contact {
    double force[3];      /* on the tool, from the body */
    double area;          /* sum of |S_i| over the active vertices */
    double mean_pressure; /* |force| / area (0 without contact) */
    int active_vertices;  /* vertices the tool pushes */
    int iterations;       /* active-set iterations of the last increment */
} fbf_tool_contact;

/* fbf_tool_def_init and fbf_default_tool_def: as fbf_body_def_init and fbf_default_body_def, for
 * a tool: the defaults (a frictionless plane at the origin), with the caller's size and header
 * version. */
FBF_API fbf_status fbf_tool_def_init(fbf_tool_def *def, size_t size, int header_version);
FBF_INLINE fbf_tool_def fbf_default_tool_def(void)
{
    fbf_tool_def def;
    (void)fbf_tool_def_init(&def, sizeof def, FBF_VERSION_NUMBER);
    return def;
}
/* Adds a tool at def's pose; *id receives its number (>= 0). The tool acts from the next step.
 * Validated: shape, sizes, a hull of at least 4 points not in one plane, a unit quaternion (to
 * 1e-6), finite values. */
FBF_API fbf_status fbf_body_add_tool(fbf_body *body, const fbf_tool_def *def, int *id);
/* Target pose, reached over the next fbf_body_step (positions interpolated, rotations by slerp). */
FBF_API fbf_status fbf_body_set_tool_pose(fbf_body *body, int id, const double position[3],
                                          const double rotation[4]);
/* Removes the tool; its contact forces are released over the next step. */
FBF_API fbf_status fbf_body_remove_tool(fbf_body *body, int id);
/* The tool's force, contact area, mean pressure and active vertices after the last step. */
FBF_API fbf_status fbf_body_get_tool_contact(const fbf_body *body, int id, fbf_tool_contact *out);
/* 3N: the force of the tools on each vertex (0 where none pushes). Cost: an O(N) copy. */
FBF_API fbf_status fbf_body_get_contact_forces(const fbf_body *body, double *xyz);
/* The pose the last step reached (3 doubles, and a unit quaternion x, y, z, w; either may be
 * NULL); since 0.7.0. */
FBF_API fbf_status fbf_body_get_tool_pose(const fbf_body *body, int id, double position[3],
                                          double rotation[4]);
/* The net force (3 doubles) and torque about the tool frame's origin (3 doubles; NULL: not
 * wanted) of the body on tool `id` after the last step: the sum over the vertices it pushes of
 * -f_i and of (x_i - origin) x (-f_i), with x_i the vertex's position now. O(1): summed when
 * the step ends (since 0.7.0). */
FBF_API fbf_status fbf_body_get_tool_force(const fbf_body *body, int id, double force[3],
                                           double torque[3]);

/* ---------------------------------------------------------------------------------------------
 * Haptics (since 0.7.0; README "Haptics"): a tool's force at the device's rate (1-10 kHz) while
 * the body steps at the picture's (30-60 Hz), the two-rate scheme with the body's exact
 * response columns.
 *
 * fbf_haptic_sync, on the simulation thread, steps the body to the last pose the device gave
 * and then builds the contact model of that state: the candidate rows (every vertex within a
 * margin of the tool that its free axes can move out of it: 1 % of the body's extent plus
 * twice the tool's travel since the previous sync), their tool normals and tangent planes, the
 * contact compliance W = C H C^T between them (from the response columns of the factor, src/
 * columns.c), the forces of the step and the Cholesky factor of the active block. It publishes
 * the model by a triple buffer (an atomic exchange of one index: no lock, no torn read).
 *
 * fbf_haptic_force, on the device's thread, takes the newest published model and solves the
 * contact problem of the tool at the pose given on it exactly (an active set on W with the
 * Cholesky factor updated by rows, O(m^2) per tick for m active rows and independent of the
 * mesh's size; an inactive row is measured only when its last gap and the change since allow it
 * inside): each candidate's distance to the tool at the tick's pose is the tool's closed form
 * (plane, box, sphere, capsule, cylinder) or, for hulls and support functions, its tangent plane
 * at the sync carried with the tool's rigid motion; the body responds through W, the force is
 * along the tool's normal where each vertex then is, and other tools keep the forces of the
 * last step. The torque costs O(m k) more for k rows (the vertices' motion), as does a curved
 * tool's force. For a plane tool and a body whose step is linear (linear mode, FBF_VOLUME_PAPER) the
 * force is the one a full fbf_body_step at that pose gives, to rounding, while no vertex beyond
 * the candidates is reached; for curved tools and the exact volume it is that step's to second
 * order in the pose's change since the sync (README gives measured figures). The force is
 * continuous in the pose (the contact problem's solution is), also when rows join or leave;
 * when a tick takes a new model, the difference between the last tick's force and the new
 * model's is added back and faded out linearly over as many ticks as the last model lasted (at
 * most 64; fbf_haptic_info.correction), so a handover does not jump either. It
 * reads only the haptic's own memory: it does not touch the body, allocates nothing and may
 * run while fbf_haptic_sync steps the body. One thread at a time calls fbf_haptic_force and one
 * (another, or the same) calls fbf_haptic_sync; fbf_body_haptic_begin and fbf_haptic_end must
 * not run concurrently with either.
 *
 * Requirements (else FBF_E_UNSUPPORTED with a message): linear mode; a frictionless tool
 * (FBF_FRICTION_NONE); every axis held by a fixed vertex (a body that only tools hold has a
 * rigid translation the tick does not model); a compiler with atomics (GCC, Clang, MSVC). The
 * body must outlive the haptic and the tool must not be removed while it lives.
 * Memory: three copies of the model, each about 5 k^2 doubles for k candidate rows, plus the
 * body's response columns of the candidates (72 N bytes each, pinned while the haptic lives). */
typedef struct fbf_haptic fbf_haptic;

/* A haptic for tool `id` of the body at its current state (fbf_haptic_sync is run once, without
 * a step, to build the first model). *out receives it; NULL on failure. */
FBF_API fbf_status fbf_body_haptic_begin(fbf_body *body, int tool_id, fbf_haptic **out);
/* The device's tick: the force (3 doubles, on the tool from the body) and torque about the
 * tool frame's origin (3 doubles, NULL: not wanted) with the tool at this pose (position: 3
 * finite doubles; rotation: a unit quaternion x, y, z, w, or NULL for the tool's rotation at
 * the last sync). The pose is kept for the next fbf_haptic_sync. FBF_E_INVALID_ARGUMENT or
 * FBF_E_NOT_FINITE for a bad pose, or one so far from the model's that its numbers overflow
 * (force and torque untouched, the pose not kept). */
FBF_API fbf_status fbf_haptic_force(fbf_haptic *h, const double position[3],
                                    const double rotation[4], double force[3], double torque[3]);
/* The frame's call: sets the tool's target pose to the last pose fbf_haptic_force was given (if
 * any since the last sync), fbf_body_step(body, 1), and publishes the model of the new state.
 * A failed step (its status and message are the body's: fbf_body_get_last_error) leaves the
 * body as it was and the ticks on the last model. */
FBF_API fbf_status fbf_haptic_sync(fbf_haptic *h);
/* Frees the haptic (NULL: nothing); the body and its tool stay as they are. */
FBF_API void fbf_haptic_end(fbf_haptic *h);

/* What the last fbf_haptic_force did, for the device's thread. */
typedef struct fbf_haptic_info {
    int candidates;     /* rows of the model in use */
    int active;         /* rows the tick's solution pushes */
    int changes;        /* rows that joined or left the active set in the tick */
    int exact;          /* 1: the tick's contact problem was solved exactly; 0: its active set
                           did not settle (or a row could not join: W semidefinite) and the
                           force is the last iterate's */
    long model;         /* the number of the model in use (1 after begin, +1 per sync) */
    double penetration; /* the deepest a candidate is left inside the tool (0 when exact);
                           vertices beyond the candidates are not checked */
    double correction[3]; /* the blend added to the model's force (fbf_haptic_force) */
} fbf_haptic_info;
/* Fills *out with what the last fbf_haptic_force did. */
FBF_API fbf_status fbf_haptic_get_info(const fbf_haptic *h, fbf_haptic_info *out);

/* =============================================================================================
 * 7. Read-outs: values of the body now (the getters of values return 0 or NaN for NULL;
 * those that fill arrays return an fbf_status).
 */
FBF_API int fbf_body_get_vertex_count(const fbf_body *body); /* N; 0 for NULL */
/* Number of bulk fibers kept (unordered pairs): N(N-1)/2 without culling or cutoff. 0 for NULL. */
FBF_API long long fbf_body_get_fiber_count(const fbf_body *body);
/* 3*N doubles, or floats; cost: an O(N) copy (and conversion). */
FBF_API fbf_status fbf_body_get_positions(const fbf_body *body, double *xyz);
FBF_API fbf_status fbf_body_get_positions_f(const fbf_body *body, float *xyz);
/* 3*N doubles: fbf_body_get_rest_positions the rest positions, fbf_body_get_displacements the
 * displacements (positions - rest positions). */
FBF_API fbf_status fbf_body_get_rest_positions(const fbf_body *body, double *xyz);
FBF_API fbf_status fbf_body_get_displacements(const fbf_body *body, double *xyz);
/* S_i of the current shape (Eq. 1-2), 3*N doubles. Cost: an O(N) copy; the first call after a
 * linear drag frame O(N + F) (a frame leaves the geometry to its first reader: it fills a cache
 * of the body, see the threads above). */
FBF_API fbf_status fbf_body_get_vertex_areas(const fbf_body *body, double *xyz);
/* Area-weighted vertex normals of the current shape (since 0.8.0): for each vertex the sum of
 * its triangles' (p1 - p0) x (p2 - p0), scaled to unit length, 3*N values; outward for a body's
 * counter-clockwise triangles. A vertex whose sum is zero gets (0, 0, 0). Computed from the
 * positions and triangles on each call, O(N + F), no cache (safe from several threads reading
 * one body). _f writes floats (for a renderer's vertex buffer). */
FBF_API fbf_status fbf_body_get_normals(const fbf_body *body, double *xyz);
FBF_API fbf_status fbf_body_get_normals_f(const fbf_body *body, float *xyz);
FBF_API double fbf_body_get_pressure(const fbf_body *body); /* accumulated P; NaN for NULL */
/* The enclosed volume now, O(F) (a pass over the triangles); NaN for NULL. */
FBF_API double fbf_body_get_volume(const fbf_body *body);
/* The enclosed volume of the rest shape; NaN for NULL. */
FBF_API double fbf_body_get_rest_volume(const fbf_body *body);
/* The FBF_AXIS_* bits fbf_body_fix fixed on the vertex (an axis only tools hold, which the step
 * pins on a vertex internally, is not one); 0 for NULL or a vertex out of range. Since 0.4.0;
 * fbf_body_get_fixed gives every vertex's. */
FBF_API int fbf_body_get_fixed_axes(const fbf_body *body, int vertex);
/* Since 0.5.0. */
FBF_API int fbf_body_get_triangle_count(const fbf_body *body); /* 0 for NULL */
/* 3*F ints: the triangles given at create (0-based, counter-clockwise from outside). */
FBF_API fbf_status fbf_body_get_triangles(const fbf_body *body, int *tri);
/* N entries: the FBF_AXIS_* bits each vertex has fixed (0: free). */
FBF_API fbf_status fbf_body_get_fixed(const fbf_body *body, unsigned *axes);
/* The current shape as a new mesh (positions now, the body's triangles), so a deformed body can
 * be saved with fbf_mesh_save_obj; release it with fbf_mesh_free. allocator: NULL for
 * malloc/free. On failure *out is left zeroed. */
FBF_API fbf_status fbf_body_to_mesh(const fbf_body *body, const fbf_allocator *allocator,
                                    fbf_mesh *out);
/* 3N: the force each fixed axis of a vertex exerts on its support (0 on free axes), summed over
 * the increments since create or reset: the haptic answer to a drag (a prescribed
 * displacement), also without tools. They balance the loads: the sum over the vertices of the
 * reactions equals that of the contact forces, the applied forces and the hydrostatic loads
 * the increments applied. Cost: nonlinear mode an O(N) copy; linear mode the first call after a
 * change of the state (a step, failed or not, reset, fix, grab, setter) O(fixed axes x N) (the
 * stiffness rows of the fixed axes times the displacement, as summing them per increment would
 * cost every frame), which fills a cache of the body (see the threads above): further calls
 * until the next change cost an O(N) copy and return the same bits. */
FBF_API fbf_status fbf_body_get_reactions(const fbf_body *body, double *xyz);

/* =============================================================================================
 * 8. Advanced: the solvers of this build, factoring at a chosen moment, the state hash,
 * timings and step statistics. The paper's routines, on its 1-based arrays, are in
 * <fiberfluid/paper.h>.
 */
/* The solver's name ("auto", "dense_lu", "block", "sparse", "sparse_lu"; NULL for a value that is
 * not an fbf_solver) and whether this build has it (fbf_solver_available: SPARSE and SPARSE_LU
 * need SuiteSparse). */
FBF_API const char *fbf_solver_name(fbf_solver solver);
FBF_API int fbf_solver_available(fbf_solver solver);
/* Factors the body's matrix now, at a moment the host chooses (since 0.4.0): nonlinear mode the
 * current shape's (the next increments precondition with it), linear mode the rest shape's when
 * a change is pending (a new modulus, fixes held as constraints or freed; else nothing). The
 * body's state does not change; after a failure the next step factors. FBF_E_SINGULAR (with a
 * message) for a body no fix or tool holds. */
FBF_API fbf_status fbf_body_refactor(fbf_body *body);
/* A 64-bit hash (FNV-1a) of the bits of the current positions, the accumulated pressure and the
 * applied loads (acceleration, forces, prescribed displacements): equal on two runs with the same
 * inputs, library and thread settings (README, "Determinism"). 0 for NULL. */
FBF_API uint64_t fbf_body_get_state_hash(const fbf_body *body);

/* Wall-clock seconds spent in the last fbf_body_step, summed over its increments. */
typedef struct fbf_timings {
    double assembly; /* building the matrix and right-hand sides */
    double factor;   /* factorizations */
    double solve;    /* back-substitutions and updates */
} fbf_timings;
/* Writes min(size, sizeof the library's fbf_timings) bytes of the timings to out: size is the
 * caller's sizeof(fbf_timings) (fields a newer header has and this library lacks are zeroed). */
FBF_API fbf_status fbf_body_get_timings_sized(const fbf_body *body, fbf_timings *out, size_t size);
FBF_INLINE fbf_status fbf_body_get_timings(const fbf_body *body, fbf_timings *out)
{
    return fbf_body_get_timings_sized(body, out, sizeof *out);
}

/* What the last fbf_body_step did (since 0.3.0); of a failed step, what it did before failing. */
typedef struct fbf_step_stats {
    int increments;        /* increments accepted */
    int rejected;          /* increments taken again at half the size (tolerance > 0) */
    int volume_iterations; /* Newton iterations on the volume, summed over the increments */
    int refactorizations;  /* matrix factorizations (linear mode: 1 when the rest shape's matrix
                              was factored in this step, else 0) */
    double max_error;      /* the largest error estimate of an accepted increment (see
                              tolerance); 0 when none was computed (Euler, no tolerance) */
    double volume_error;   /* (V - V_target) / V_target after the step */
    /* Since 0.4.0. */
    int krylov_iterations; /* conjugate-gradient iterations (nonlinear mode, refactor_iterations) */
    int column_solves;     /* solves done as combinations of cached columns (column_cache_bytes) */
    /* Since 0.6.0. Tools on fixed vertices (README "Rigid tools"): a vertex fixed in some axes
     * is pushed along its free ones, and the part of the push along its fixed axes goes to its
     * support (in fbf_body_get_reactions). A vertex a tool cannot push, fixed in all axes or
     * with its free axes tangent to the tool (fixed in z under a plate normal to z), stays
     * where its support holds it, inside the tool, with no contact force of its own. After the
     * step (its last increment): */
    int tool_blocked_vertices; /* such vertices inside a tool by more than 1e-9 of the rest
                                  bounding-box diagonal */
    double tool_blocked_depth; /* the deepest of them inside its tool (0: none) */
} fbf_step_stats;
/* Writes min(size, sizeof the library's fbf_step_stats) bytes of the stats to out and zeroes the
 * rest of a larger size (fields a newer header has and this library lacks), as the timings. */
FBF_API fbf_status fbf_body_get_stats_sized(const fbf_body *body, fbf_step_stats *out,
                                            size_t size);
FBF_INLINE fbf_status fbf_body_get_stats(const fbf_body *body, fbf_step_stats *out)
{
    return fbf_body_get_stats_sized(body, out, sizeof *out);
}

/* =============================================================================================
 * 9. Old names (aliases, kept until 1.0). Each is the same function as its get_ name above
 * (the same result for every argument, NULL included); new code should use the get_ names,
 * which are new after 0.5.0 (CHANGELOG, "Unreleased").
 */
FBF_API int fbf_body_vertex_count(const fbf_body *body);         /* fbf_body_get_vertex_count */
FBF_API int fbf_body_triangle_count(const fbf_body *body);       /* fbf_body_get_triangle_count */
FBF_API long long fbf_body_fiber_count(const fbf_body *body);    /* fbf_body_get_fiber_count */
FBF_API double fbf_body_pressure(const fbf_body *body);          /* fbf_body_get_pressure */
FBF_API double fbf_body_volume(const fbf_body *body);            /* fbf_body_get_volume */
FBF_API double fbf_body_rest_volume(const fbf_body *body);       /* fbf_body_get_rest_volume */
FBF_API int fbf_body_is_fixed(const fbf_body *body, int vertex); /* fbf_body_get_fixed_axes */
FBF_API const char *fbf_body_last_error(const fbf_body *body);   /* fbf_body_get_last_error */
FBF_API uint64_t fbf_body_state_hash(const fbf_body *body);      /* fbf_body_get_state_hash */

#endif /* FIBERFLUID_H */
