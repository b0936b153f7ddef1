/*
 * fbf-bitwise: a bit-for-bit regression harness for refactors that must not change behaviour.
 *
 * It runs a fixed list of named cases through the public API alone (include/fiberfluid.h) and
 * prints every observable result as hex floats (%a): the status of every call (and the message
 * of a failed one), and after each step all vertex positions, the pressure, the volume, the
 * reactions, the contact forces, the step's stats, fbf_body_state_hash and every tool's contact
 * read-out (the derived arrays, displacements, vertex areas, float positions and fixed axes, as
 * a 64-bit FNV-1a hash of their bytes). Two runs of two builds that behave the same print the
 * same bytes; one ulp anywhere shows in `diff`.
 *
 * Usage (tests/bitwise/README.md):
 *   make bitwise                      builds build/bitwise/fbf-bitwise against build/libfiberfluid.a
 *                                     and runs it into build/bitwise/now.txt
 *   make bitwise-base REV=<git rev>   the same harness against <rev>'s library (in a temporary git
 *                                     worktree) diffed with this tree's: "bitwise: N cases
 *                                     identical", or the first differing lines and exit 1
 *                                     (= scripts/bitwise.sh <rev>)
 *   build/bitwise/fbf-bitwise [--list] [substring]
 *                                     all cases, the names only, or the cases whose name contains
 *                                     the substring
 * Environment: FBF_MESHES, the folder of liver2.obj (default ../shared/meshes). The Makefile
 * and the script run it with OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 (CHOLMOD's BLAS).
 *
 * Lines that start with "~" are the library's version and what depends on how many allocations
 * the library makes (the failing-allocation cases: how many attempts failed, the out-of-memory
 * messages, which name the allocation): a refactor that moves allocations changes them without
 * changing a result. scripts/bitwise.sh leaves them out of the comparison unless BITWISE_STRICT=1.
 * What the cases check about them (every failed call returned FBF_E_NOMEM, left the body as it
 * was and leaked nothing) is printed on ordinary lines, and so is the state after the call that
 * succeeded.
 *
 * Nothing is printed that differs from run to run (no timings, no addresses); the run time goes
 * to stderr.
 */
#include <fiberfluid.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_TOOLS 8

/* ---------------------------------------------------------------------------------------------
 * Output.
 */

static void put_status(const char *what, fbf_status st, const fbf_body *b)
{
    printf("%s: %s (%d)", what, fbf_status_string(st), (int)st);
    if (st != FBF_OK && b) printf(" [%s]", fbf_body_last_error(b));
    printf("\n");
}

static uint64_t fnv1a(const void *data, size_t n)
{
    const unsigned char *p = data;
    uint64_t h = 14695981039346656037ull;
    size_t i;
    for (i = 0; i < n; i++) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

static void put_vec3(const char *label, int i, const double *v)
{
    printf("  %s[%d] %a %a %a\n", label, i, v[0], v[1], v[2]);
}

static int is_positive_zero3(const double *v)
{
    static const double zero[3] = {0.0, 0.0, 0.0};
    return memcmp(v, zero, sizeof zero) == 0;
}

/* Every vertex's triple. */
static void put_all(const char *label, const double *xyz, int n)
{
    int i;
    for (i = 0; i < n; i++) put_vec3(label, i, xyz + 3 * i);
}

/* The triples that are not all +0 (their count first): reactions and contact forces are zero on
 * most vertices. */
static void put_nonzero(const char *label, const double *xyz, int n)
{
    int i, count = 0;
    for (i = 0; i < n; i++) count += !is_positive_zero3(xyz + 3 * i);
    printf("  %s: %d nonzero\n", label, count);
    for (i = 0; i < n; i++)
        if (!is_positive_zero3(xyz + 3 * i)) put_vec3(label, i, xyz + 3 * i);
}

static double *new_doubles(size_t n)
{
    double *p = calloc(n ? n : 1, sizeof *p);
    if (!p) {
        fprintf(stderr, "fbf-bitwise: out of memory\n");
        exit(2);
    }
    return p;
}

/* A getter of 3N doubles: its status, then every triple (all) or the nonzero ones. */
typedef fbf_status (*xyz_getter)(const fbf_body *b, double *xyz);

static void put_field(const fbf_body *b, const char *label, xyz_getter get, int all)
{
    const int n = fbf_body_vertex_count(b);
    double *xyz = new_doubles(3 * (size_t)n);
    const fbf_status st = get(b, xyz);
    if (st != FBF_OK) put_status(label, st, b);
    else if (all) put_all(label, xyz, n);
    else put_nonzero(label, xyz, n);
    free(xyz);
}

/* A getter's status and the hash of what it wrote. */
static void put_hash_of_doubles(const fbf_body *b, const char *label, xyz_getter get)
{
    const size_t count = 3 * (size_t)fbf_body_vertex_count(b);
    double *xyz = new_doubles(count);
    const fbf_status st = get(b, xyz);
    printf("  %s: %s #%016llx\n", label, fbf_status_string(st),
           (unsigned long long)fnv1a(xyz, count * sizeof *xyz));
    free(xyz);
}

static void put_derived(const fbf_body *b)
{
    const size_t n = (size_t)fbf_body_vertex_count(b);
    float *xf = calloc(3 * n + 1, sizeof *xf);
    unsigned *axes = calloc(n + 1, sizeof *axes);
    fbf_status st;
    if (!xf || !axes) exit(2);
    put_hash_of_doubles(b, "displacements", fbf_body_get_displacements);
    put_hash_of_doubles(b, "vertex_areas", fbf_body_get_vertex_areas);
    st = fbf_body_get_positions_f(b, xf);
    printf("  positions_f: %s #%016llx\n", fbf_status_string(st),
           (unsigned long long)fnv1a(xf, 3 * n * sizeof *xf));
    st = fbf_body_get_fixed(b, axes);
    printf("  fixed: %s #%016llx\n", fbf_status_string(st),
           (unsigned long long)fnv1a(axes, n * sizeof *axes));
    free(xf);
    free(axes);
}

static void put_stats(const fbf_body *b)
{
    fbf_step_stats s;
    const fbf_status st = fbf_body_get_stats(b, &s);
    if (st != FBF_OK) {
        put_status("  stats", st, b);
        return;
    }
    printf("  stats: increments %d rejected %d volume_iterations %d refactorizations %d "
           "max_error %a volume_error %a krylov_iterations %d column_solves %d\n",
           s.increments, s.rejected, s.volume_iterations, s.refactorizations, s.max_error,
           s.volume_error, s.krylov_iterations, s.column_solves);
}

static void put_scalars(const fbf_body *b)
{
    printf("  pressure %a volume %a rest_volume %a hash %016llx fibers %lld\n",
           fbf_body_pressure(b), fbf_body_volume(b), fbf_body_rest_volume(b),
           (unsigned long long)fbf_body_state_hash(b), fbf_body_fiber_count(b));
}

/* ---------------------------------------------------------------------------------------------
 * A body and the tools added to it (removed ones stay listed: their read-out is an error).
 */
typedef struct tracked {
    fbf_body *body;
    const char *name;
    int steps;
    int tools[MAX_TOOLS];
    int tool_count;
} tracked;

static void put_tools(const tracked *t)
{
    int k;
    for (k = 0; k < t->tool_count; k++) {
        fbf_tool_contact c;
        const fbf_status st = fbf_body_get_tool_contact(t->body, t->tools[k], &c);
        if (st != FBF_OK) {
            printf("  tool %d: %s\n", t->tools[k], fbf_status_string(st));
            continue;
        }
        printf("  tool %d: force %a %a %a area %a mean_pressure %a active %d iterations %d\n",
               t->tools[k], c.force[0], c.force[1], c.force[2], c.area, c.mean_pressure,
               c.active_vertices, c.iterations);
    }
}

/* Everything the body shows. */
static void put_state(const tracked *t)
{
    const fbf_body *b = t->body;
    put_stats(b);
    put_scalars(b);
    put_field(b, "x", fbf_body_get_positions, 1);
    put_field(b, "reaction", fbf_body_get_reactions, 0);
    put_field(b, "contact", fbf_body_get_contact_forces, 0);
    put_tools(t);
    put_derived(b);
}

static fbf_status step(tracked *t, int increments)
{
    char what[128];
    const fbf_status st = fbf_body_step(t->body, increments);
    snprintf(what, sizeof what, "%s step %d (%d increments)", t->name, ++t->steps, increments);
    put_status(what, st, t->body);
    put_state(t);
    return st;
}

/* A call's status, named by the call and the body. */
static fbf_status call(const tracked *t, const char *what, fbf_status st)
{
    char line[160];
    snprintf(line, sizeof line, "%s %s", t->name, what);
    put_status(line, st, t->body);
    return st;
}

static void release(tracked *t)
{
    fbf_body_destroy(t->body);
    t->body = NULL;
}

/* ---------------------------------------------------------------------------------------------
 * Meshes (made once).
 */
static fbf_mesh sphere2, sphere1, torus, dome;
static fbf_mesh liver2;
static int have_liver2;

static void make_meshes(void)
{
    char path[1024], err[FBF_ERROR_SIZE] = "";
    const char *dir = getenv("FBF_MESHES");
    fbf_status st;
    printf("mesh icosphere(2): %s\n", fbf_status_string(fbf_mesh_icosphere(2, 1.0, NULL, &sphere2)));
    printf("mesh icosphere(1): %s\n", fbf_status_string(fbf_mesh_icosphere(1, 1.0, NULL, &sphere1)));
    printf("mesh torus: %s\n", fbf_status_string(fbf_mesh_torus(1.0, 0.3, 24, 8, NULL, &torus)));
    printf("mesh dome: %s\n", fbf_status_string(fbf_mesh_dome(12, 4, 1.0, 0.8, NULL, &dome)));
    snprintf(path, sizeof path, "%s/liver2.obj", dir && *dir ? dir : "../shared/meshes");
    st = fbf_mesh_load_obj(path, NULL, &liver2, err, sizeof err);
    have_liver2 = st == FBF_OK;
    printf("mesh liver2.obj: %s%s%s\n", fbf_status_string(st), have_liver2 ? "" : " ", err);
    if (!have_liver2) fprintf(stderr, "fbf-bitwise: cannot read %s (%s)\n", path, err);
}

static void free_meshes(void)
{
    fbf_mesh_free(&sphere2);
    fbf_mesh_free(&sphere1);
    fbf_mesh_free(&torus);
    fbf_mesh_free(&dome);
    fbf_mesh_free(&liver2);
}

static void z_range(const fbf_mesh *m, double *lo, double *hi)
{
    int i;
    *lo = HUGE_VAL, *hi = -HUGE_VAL;
    for (i = 0; i < m->vertex_count; i++) {
        *lo = fmin(*lo, m->positions[3 * i + 2]);
        *hi = fmax(*hi, m->positions[3 * i + 2]);
    }
}

/* The vertex with the lowest z (the first of equals). */
static int lowest_vertex(const fbf_mesh *m)
{
    int i, v = 0;
    for (i = 1; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] < m->positions[3 * v + 2]) v = i;
    return v;
}

/* The vertex nearest (x, y, z) at rest. */
static int nearest_vertex(const fbf_mesh *m, double x, double y, double z)
{
    int i, v = 0;
    double best = HUGE_VAL;
    for (i = 0; i < m->vertex_count; i++) {
        const double *p = m->positions + 3 * i;
        const double d = (p[0] - x) * (p[0] - x) + (p[1] - y) * (p[1] - y) + (p[2] - z) * (p[2] - z);
        if (d < best) best = d, v = i;
    }
    return v;
}

/* ---------------------------------------------------------------------------------------------
 * Bodies.
 */

/* The defaults with the mesh, Y = 3 on each axis, gamma = 1, rho = 1. */
static fbf_body_def mesh_def(const fbf_mesh *m, fbf_mode mode, fbf_solver solver)
{
    fbf_body_def def = fbf_default_body_def();
    def.vertex_count = m->vertex_count, def.positions = m->positions;
    def.triangle_count = m->triangle_count, def.triangles = m->triangles;
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 1.0;
    def.density = 1.0;
    def.mode = mode;
    def.solver = solver;
    return def;
}

/* Creates t's body (printing the status and the message of a failure); 0 on failure. */
static int create(tracked *t, const char *name, const fbf_body_def *def)
{
    char err[FBF_ERROR_SIZE] = "";
    fbf_status st;
    memset(t, 0, sizeof *t);
    t->name = name;
    st = fbf_body_create_ex(def, &t->body, err, sizeof err);
    printf("%s create: %s (%d)%s%s%s\n", name, fbf_status_string(st), (int)st,
           st == FBF_OK ? "" : " [", err, st == FBF_OK ? "" : "]");
    if (st != FBF_OK) return 0;
    printf("  vertices %d triangles %d\n", fbf_body_vertex_count(t->body),
           fbf_body_triangle_count(t->body));
    put_scalars(t->body);
    return 1;
}

/* Fixes `axes` of the vertices with rest z >= hi - fraction (hi - lo); prints the count. */
static void fix_top(tracked *t, const fbf_mesh *m, double fraction, unsigned axes)
{
    double lo, hi;
    int i, count = 0;
    fbf_status st = FBF_OK;
    z_range(m, &lo, &hi);
    for (i = 0; i < m->vertex_count && st == FBF_OK; i++)
        if (m->positions[3 * i + 2] >= hi - fraction * (hi - lo)) {
            st = fbf_body_fix(t->body, i, axes);
            count++;
        }
    printf("%s fix %d vertices (axes %u) at the top: %s\n", t->name, count, axes,
           fbf_status_string(st));
}

static int hang(tracked *t, const char *name, const fbf_mesh *m, const fbf_body_def *def)
{
    if (!create(t, name, def)) return 0;
    fix_top(t, m, 0.1, FBF_AXIS_ALL);
    return 1;
}

static void set_acceleration(tracked *t, double x, double y, double z)
{
    const double a[3] = {x, y, z};
    call(t, "set_acceleration", fbf_body_set_acceleration(t->body, a));
}

static void set_force(tracked *t, int v, double x, double y, double z)
{
    const double f[3] = {x, y, z};
    char what[64];
    snprintf(what, sizeof what, "set_force %d", v);
    call(t, what, fbf_body_set_force(t->body, v, f));
}

static void set_displacement(tracked *t, int v, double x, double y, double z)
{
    const double d[3] = {x, y, z};
    char what[64];
    snprintf(what, sizeof what, "set_displacement %d", v);
    call(t, what, fbf_body_set_displacement(t->body, v, d));
}

static void fix(tracked *t, int v, unsigned axes)
{
    char what[64];
    snprintf(what, sizeof what, "fix %d axes %u", v, axes);
    call(t, what, fbf_body_fix(t->body, v, axes));
}

/* The standard program on a hung sphere: gravity and a point force on the lowest vertex, grown,
 * tilted, released, over four steps. */
static void standard_loads(tracked *t, const fbf_mesh *m)
{
    const int v = lowest_vertex(m);
    set_acceleration(t, 0.0, 0.0, -0.5);
    set_force(t, v, 0.05, 0.02, -0.1);
    step(t, 2);
    set_force(t, v, 0.1, -0.03, -0.2);
    step(t, 2);
    set_acceleration(t, 0.1, 0.0, -0.5);
    step(t, 1);
    set_force(t, v, 0.0, 0.0, 0.0);
    step(t, 3);
}

/* ---------------------------------------------------------------------------------------------
 * Cases. Each gets its entry of the table (solver, mode, a variant number).
 */
typedef struct harness_case harness_case;
struct harness_case {
    const char *name;
    void (*run)(const harness_case *c);
    fbf_solver solver;
    fbf_mode mode;
    int variant;
};

/* Every solver x mode: the standard program on the hung 162-vertex sphere. */
static void run_solver(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    if (!fbf_solver_available(c->solver)) {
        printf("solver %s: not in this build, skipped\n", fbf_solver_name(c->solver));
        return;
    }
    if (!hang(&t, c->name, &sphere2, &def)) return;
    standard_loads(&t, &sphere2);
    release(&t);
}

/* Variants of the scheme on the standard program: 0 Euler, 1 paper volume, 2 the paper's whole
 * scheme (Euler, paper volume, penalty), 3 penalty, 4 anisotropic Y. */
static void run_scheme(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    if (c->variant == 0 || c->variant == 2) def.stepping = FBF_STEPPING_EULER;
    if (c->variant == 1 || c->variant == 2) def.volume = FBF_VOLUME_PAPER;
    if (c->variant == 2 || c->variant == 3) def.bc = FBF_BC_PENALTY;
    if (c->variant == 4) def.young[0] = 3.0, def.young[1] = 2.5, def.young[2] = 2.0;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    standard_loads(&t, &sphere2);
    release(&t);
}

/* Adaptive increments: a force large enough that some increments are halved. variant 1: Euler. */
static void run_tolerance(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    const int v = lowest_vertex(&sphere2);
    def.tolerance = 2e-4;
    def.max_increments = 200;
    if (c->variant == 1) def.stepping = FBF_STEPPING_EULER;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.5);
    set_force(&t, v, 0.6, 0.0, -0.8);
    step(&t, 1);
    set_force(&t, v, -0.4, 0.3, -0.4);
    step(&t, 2);
    release(&t);
}

/* The torus culled (variant 1: recull each step), hung by its top ring and pulled sideways. */
static void run_torus(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&torus, c->mode, c->solver);
    const int v = nearest_vertex(&torus, 1.3, 0.0, 0.0);
    def.cull_concave = 1;
    def.recull_each_step = c->variant == 1;
    if (!hang(&t, c->name, &torus, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.3);
    set_force(&t, v, -0.3, 0.0, -0.1);
    step(&t, 2);
    set_force(&t, v, -0.6, 0.1, -0.1);
    step(&t, 2);
    release(&t);
}

/* A fiber cutoff (bulk fibers longer than 1.2 at rest left out). */
static void run_cutoff(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    def.fiber_cutoff = 1.2;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    standard_loads(&t, &sphere2);
    release(&t);
}

/* The exponential law, alpha = 2 (nonlinear). */
static void run_young_law(const harness_case *c)
{
    static double alpha = 2.0;
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    def.young_law = fbf_young_exponential;
    def.young_law_user = &alpha;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    standard_loads(&t, &sphere2);
    release(&t);
}

/* Prescribed displacements: the top cap fixed, one of its vertices moved (a moving support),
 * then a second support, then back. variant 1: penalty. */
static void run_displacement(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    const int top = nearest_vertex(&sphere2, 0.0, 0.0, 1.0);
    const int side = nearest_vertex(&sphere2, 1.0, 0.0, 0.0);
    if (c->variant == 1) def.bc = FBF_BC_PENALTY;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.4);
    set_displacement(&t, top, 0.05, 0.0, 0.03);
    step(&t, 2);
    fix(&t, side, FBF_AXIS_X | FBF_AXIS_Y);
    set_displacement(&t, side, -0.04, 0.02, 0.0);
    step(&t, 2);
    set_displacement(&t, side, 0.0, 0.0, 1.0); /* z is not fixed: refused */
    set_displacement(&t, top, 0.0, 0.0, 0.0);
    step(&t, 1);
    release(&t);
}

/* Drag frames: forces that change every frame on one vertex (on two in the second half),
 * nothing else: linear mode's column path, nonlinear mode's CG on the factor in hand. variant 1:
 * a column cache of one vertex's columns (about 72 N bytes) and frames that alternate between two
 * vertices, so each frame evicts the other vertex's columns. */
static void run_drag(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    const int v = lowest_vertex(&sphere2), w = nearest_vertex(&sphere2, 0.7, 0.0, -0.7);
    int frame;
    if (c->variant == 1) def.column_cache_bytes = 80 * (size_t)sphere2.vertex_count;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step(&t, 1);
    for (frame = 1; frame <= 6; frame++) {
        if (c->variant == 0 || frame % 2) set_force(&t, v, 0.02 * frame, 0.0, -0.01 * frame);
        if (c->variant == 0 ? frame > 3 : frame % 2 == 0) set_force(&t, w, 0.0, 0.015 * frame, 0.0);
        step(&t, 1);
    }
    release(&t);
}

/* Fixes made after the factorization: a few (constraints on the factor in linear mode), then
 * more than 48 axes (a refactorization). */
static void run_fixes_after_factor(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    double lo, hi;
    int i, count = 0;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step(&t, 1);
    fix(&t, nearest_vertex(&sphere2, 1.0, 0.0, 0.0), FBF_AXIS_ALL);
    fix(&t, nearest_vertex(&sphere2, -1.0, 0.0, 0.0), FBF_AXIS_Z);
    set_force(&t, lowest_vertex(&sphere2), 0.1, 0.0, -0.1);
    step(&t, 1);
    z_range(&sphere2, &lo, &hi);
    for (i = 0; i < sphere2.vertex_count; i++)
        if (sphere2.positions[3 * i + 2] < lo + 0.3 && count < 20) {
            fix(&t, i, FBF_AXIS_X | FBF_AXIS_Y | FBF_AXIS_Z);
            count++;
        }
    step(&t, 1);
    set_acceleration(&t, 0.0, 0.2, -0.5);
    step(&t, 2);
    release(&t);
}

/* A fix freed, the body stepped, the fix made again (it holds where the vertex is), and a vertex
 * fixed in one axis then all. */
static void run_unfix_refix(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    const int top = nearest_vertex(&sphere2, 0.0, 0.0, 1.0);
    const int side = nearest_vertex(&sphere2, 0.0, 1.0, 0.0);
    if (!hang(&t, c->name, &sphere2, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.5);
    fix(&t, side, FBF_AXIS_Y);
    step(&t, 1);
    fix(&t, top, 0u);
    printf("  is_fixed(top) %d is_fixed(side) %d\n", fbf_body_is_fixed(t.body, top),
           fbf_body_is_fixed(t.body, side));
    set_acceleration(&t, 0.1, 0.0, -0.5);
    step(&t, 1);
    fix(&t, top, FBF_AXIS_ALL);
    fix(&t, side, FBF_AXIS_ALL);
    step(&t, 1);
    fix(&t, side, 0u);
    step(&t, 2);
    release(&t);
}

/* fbf_body_refactor: on a body no fix holds (refused), with nothing pending, after a new
 * modulus, after new fixes, between drag frames. */
static void run_refactor(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    const double young[3] = {4.0, 4.0, 3.5};
    if (!create(&t, c->name, &def)) return;
    call(&t, "refactor (nothing fixed)", fbf_body_refactor(t.body));
    fix_top(&t, &sphere2, 0.1, FBF_AXIS_ALL);
    call(&t, "refactor", fbf_body_refactor(t.body));
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step(&t, 1);
    call(&t, "refactor (nothing pending)", fbf_body_refactor(t.body));
    call(&t, "set_young", fbf_body_set_young(t.body, young));
    call(&t, "refactor (new modulus)", fbf_body_refactor(t.body));
    step(&t, 1);
    fix(&t, lowest_vertex(&sphere2), FBF_AXIS_X);
    call(&t, "refactor (new fix)", fbf_body_refactor(t.body));
    set_force(&t, nearest_vertex(&sphere2, 1.0, 0.0, 0.0), 0.0, 0.1, -0.1);
    step(&t, 2);
    release(&t);
}

/* ---------------------------------------------------------------------------------------------
 * Tools.
 */
static const double identity_rot[4] = {0.0, 0.0, 0.0, 1.0};
static const double flip_x_rot[4] = {1.0, 0.0, 0.0, 0.0}; /* 180 degrees about x */

static int add_tool(tracked *t, const fbf_tool_def *td, const char *what)
{
    int id = -1;
    const fbf_status st = fbf_body_add_tool(t->body, td, &id);
    printf("%s add_tool %s: %s (%d) id %d%s%s%s\n", t->name, what, fbf_status_string(st),
           (int)st, id, st == FBF_OK ? "" : " [", st == FBF_OK ? "" : fbf_body_last_error(t->body),
           st == FBF_OK ? "" : "]");
    if (st == FBF_OK && t->tool_count < MAX_TOOLS) t->tools[t->tool_count++] = id;
    return id;
}

static int add_plane(tracked *t, double z, const double rot[4], fbf_friction friction)
{
    fbf_tool_def td = fbf_default_tool_def();
    td.shape = FBF_TOOL_PLANE;
    td.position[2] = z;
    memcpy(td.rotation, rot, sizeof td.rotation);
    td.friction = friction;
    return add_tool(t, &td, "plane");
}

static void set_pose(tracked *t, int id, double x, double y, double z, const double rot[4])
{
    const double p[3] = {x, y, z};
    char what[64];
    snprintf(what, sizeof what, "set_tool_pose %d", id);
    call(t, what, fbf_body_set_tool_pose(t->body, id, p, rot));
}

/* The equator of the sphere fixed (|z| < 1e-9), no gravity. */
static int equator_body(tracked *t, const char *name, fbf_body_def *def)
{
    int i, count = 0;
    def->density = 0.0;
    if (!create(t, name, def)) return 0;
    for (i = 0; i < sphere2.vertex_count; i++)
        if (fabs(sphere2.positions[3 * i + 2]) < 1e-9) {
            fbf_body_fix(t->body, i, FBF_AXIS_ALL);
            count++;
        }
    printf("%s fix the equator: %d vertices\n", name, count);
    return 1;
}

/* The sphere squeezed between two plates (solid z <= -1 and z >= 1, moved in and out), every
 * solver; variant 1: the paper's volume row. */
static void run_plates(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    int lower, upper;
    if (!fbf_solver_available(c->solver)) {
        printf("solver %s: not in this build, skipped\n", fbf_solver_name(c->solver));
        return;
    }
    if (c->variant == 1) def.volume = FBF_VOLUME_PAPER;
    if (!equator_body(&t, c->name, &def)) return;
    lower = add_plane(&t, -1.0, identity_rot, FBF_FRICTION_NONE);
    upper = add_plane(&t, 1.0, flip_x_rot, FBF_FRICTION_NONE);
    set_pose(&t, lower, 0.0, 0.0, -0.9, identity_rot);
    set_pose(&t, upper, 0.0, 0.0, 0.9, flip_x_rot);
    step(&t, 2);
    set_pose(&t, lower, 0.0, 0.0, -0.85, identity_rot);
    set_pose(&t, upper, 0.0, 0.0, 0.85, flip_x_rot);
    step(&t, 2);
    set_pose(&t, lower, 0.0, 0.0, -1.1, identity_rot);
    set_pose(&t, upper, 0.0, 0.0, 1.1, flip_x_rot);
    step(&t, 2);
    release(&t);
}

/* A sphere of radius 0.5 pressed into the top of the hung-by-the-equator sphere and slid
 * sideways (a ball probe). variant 1: the host's support function of that ball. */
static void ball_support(const double dir[3], double out[3], void *user)
{
    const double r = *(const double *)user;
    const double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    int k;
    for (k = 0; k < 3; k++) out[k] = r * dir[k] / len;
}

static void run_ball(const harness_case *c)
{
    static double radius = 0.5;
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    fbf_tool_def td = fbf_default_tool_def();
    int id;
    if (!equator_body(&t, c->name, &def)) return;
    if (c->variant == 1) {
        td.shape = FBF_TOOL_SUPPORT, td.support = ball_support, td.support_user = &radius;
    } else {
        td.shape = FBF_TOOL_SPHERE, td.radius = radius;
    }
    td.position[2] = 1.51;
    id = add_tool(&t, &td, c->variant == 1 ? "support ball" : "sphere");
    set_pose(&t, id, 0.0, 0.0, 1.4, identity_rot);
    step(&t, 2);
    set_pose(&t, id, 0.1, 0.05, 1.35, identity_rot);
    step(&t, 2);
    set_pose(&t, id, 0.0, 0.0, 1.6, identity_rot);
    step(&t, 1);
    release(&t);
}

/* A box (variant 0), the hull of its corners (1), or a box support function (2) lowered onto the
 * sphere hung by its top cap, then slid along x and turned. */
static void box_support(const double dir[3], double out[3], void *user)
{
    const double *h = user;
    int k;
    for (k = 0; k < 3; k++) out[k] = dir[k] < 0.0 ? -h[k] : h[k];
}

static void box_tool(fbf_tool_def *td, int variant)
{
    static double half[3] = {0.6, 0.4, 0.3};
    static double corners[24];
    int k;
    for (k = 0; k < 8; k++) {
        corners[3 * k] = (k & 1) ? half[0] : -half[0];
        corners[3 * k + 1] = (k & 2) ? half[1] : -half[1];
        corners[3 * k + 2] = (k & 4) ? half[2] : -half[2];
    }
    if (variant == 0) td->shape = FBF_TOOL_BOX, memcpy(td->half_extents, half, sizeof half);
    if (variant == 1) td->shape = FBF_TOOL_HULL, td->points = corners, td->point_count = 8;
    if (variant == 2) td->shape = FBF_TOOL_SUPPORT, td->support = box_support, td->support_user = half;
}

static void run_box(const harness_case *c)
{
    static const double turned[4] = {0.0, 0.0, 0.25881904510252074, 0.96592582628906831};
    static const char *const names[3] = {"box", "hull", "support box"};
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    fbf_tool_def td = fbf_default_tool_def();
    int id;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    box_tool(&td, c->variant);
    td.position[2] = -1.32;
    id = add_tool(&t, &td, names[c->variant]);
    set_acceleration(&t, 0.0, 0.0, -0.3);
    set_pose(&t, id, 0.0, 0.0, -1.2, identity_rot);
    step(&t, 2);
    set_pose(&t, id, 0.15, 0.0, -1.2, identity_rot);
    step(&t, 2);
    set_pose(&t, id, 0.15, 0.05, -1.18, turned);
    step(&t, 1);
    release(&t);
}

/* A plane under the hung sphere, pushed up, then slid sideways (sliding, or sticking: variant 1). */
static void run_slide(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    const fbf_friction friction = c->variant == 1 ? FBF_FRICTION_STICK : FBF_FRICTION_NONE;
    int id;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    id = add_plane(&t, -1.05, identity_rot, friction);
    set_acceleration(&t, 0.0, 0.0, -0.5);
    set_pose(&t, id, 0.0, 0.0, -0.9, identity_rot);
    step(&t, 2);
    set_pose(&t, id, 0.1, 0.0, -0.9, identity_rot);
    step(&t, 2);
    set_pose(&t, id, 0.2, 0.05, -0.88, identity_rot);
    step(&t, 1);
    release(&t);
}

/* A plate pressed in and removed: its forces released over the next step. */
static void run_remove_tool(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    int id;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    id = add_plane(&t, -1.0, identity_rot, FBF_FRICTION_NONE);
    set_pose(&t, id, 0.0, 0.0, -0.85, identity_rot);
    step(&t, 2);
    call(&t, "remove_tool", fbf_body_remove_tool(t.body, id));
    call(&t, "remove_tool again", fbf_body_remove_tool(t.body, id));
    step(&t, 2);
    step(&t, 1);
    id = add_plane(&t, -0.95, identity_rot, FBF_FRICTION_NONE);
    step(&t, 1);
    release(&t);
}

/* A pin: a ring of low vertices fixed in x and y only, the body resting on a plane under
 * gravity: the plane alone holds z. Then the plane is removed (nothing holds z: singular). */
static void run_pin(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    double lo, hi;
    int i, count = 0, id;
    if (!create(&t, c->name, &def)) return;
    z_range(&sphere2, &lo, &hi);
    for (i = 0; i < sphere2.vertex_count; i++)
        if (sphere2.positions[3 * i + 2] < lo + 0.25) {
            fbf_body_fix(t.body, i, FBF_AXIS_X | FBF_AXIS_Y);
            count++;
        }
    printf("%s pin %d low vertices in x and y\n", t.name, count);
    call(&t, "step without a tool", fbf_body_step(t.body, 1));
    id = add_plane(&t, lo, identity_rot, FBF_FRICTION_NONE);
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step(&t, 2);
    set_pose(&t, id, 0.0, 0.0, lo + 0.05, identity_rot);
    step(&t, 2);
    call(&t, "remove_tool", fbf_body_remove_tool(t.body, id));
    step(&t, 1);
    release(&t);
}

/* ---------------------------------------------------------------------------------------------
 * Clones: the original stepped, cloned, both stepped with the same loads, then the clone alone
 * with loads of its own (variant 1: and a freed fix, so the clone factors for itself; variant 2:
 * the original destroyed first, the clone keeps the shared factor).
 */
static void same_loads(tracked *t, int v, double s)
{
    set_force(t, v, 0.1 * s, 0.0, -0.1 * s);
    set_acceleration(t, 0.05 * s, 0.0, -0.5);
}

static void compare_hashes(const tracked *a, const tracked *b)
{
    printf("  %s and %s: same state hash %s\n", a->name, b->name,
           fbf_body_state_hash(a->body) == fbf_body_state_hash(b->body) ? "yes" : "no");
}

static void run_clone(const harness_case *c)
{
    tracked t, copy;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    const int v = lowest_vertex(&sphere2);
    fbf_status st;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    same_loads(&t, v, 1.0);
    step(&t, 2);
    memset(&copy, 0, sizeof copy);
    copy.name = "clone";
    st = fbf_body_clone(t.body, &copy.body);
    put_status("clone", st, t.body);
    if (st != FBF_OK) {
        release(&t);
        return;
    }
    put_state(&copy);
    same_loads(&t, v, 2.0);
    same_loads(&copy, v, 2.0);
    step(&t, 2);
    step(&copy, 2);
    compare_hashes(&t, &copy);
    if (c->variant == 1) fix(&copy, nearest_vertex(&sphere2, 0.0, 0.0, 1.0), 0u);
    if (c->variant == 2) release(&t);
    set_force(&copy, v, -0.1, 0.1, 0.0);
    step(&copy, 1);
    if (t.body) step(&t, 1);
    release(&copy);
    release(&t);
}

/* A body with a tool is refused; after the tool's removal and a step it clones. */
static void run_clone_tools(const harness_case *c)
{
    tracked t, copy;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    fbf_body *refused = NULL;
    int id;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    id = add_plane(&t, -0.9, identity_rot, FBF_FRICTION_NONE);
    step(&t, 1);
    call(&t, "clone with a tool", fbf_body_clone(t.body, &refused));
    call(&t, "remove_tool", fbf_body_remove_tool(t.body, id));
    call(&t, "clone before the release", fbf_body_clone(t.body, &refused));
    step(&t, 1);
    memset(&copy, 0, sizeof copy);
    copy.name = "clone";
    if (call(&t, "clone", fbf_body_clone(t.body, &copy.body)) == FBF_OK) {
        set_acceleration(&copy, 0.0, 0.0, -0.5);
        set_acceleration(&t, 0.0, 0.0, -0.5);
        step(&copy, 2);
        step(&t, 2);
        compare_hashes(&t, &copy);
        release(&copy);
    }
    release(&t);
}

/* ---------------------------------------------------------------------------------------------
 * Failed steps: each followed by the state (it must be the one before) and ordinary steps.
 */

/* A force far too large for an increment (diverges), one whose accumulation overflows (not
 * finite), then ordinary loads. */
static void run_diverge(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    const int v = lowest_vertex(&sphere2);
    if (!hang(&t, c->name, &sphere2, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step(&t, 1);
    set_force(&t, v, 0.0, 0.0, -1e3);
    step(&t, 1);
    set_force(&t, v, 0.0, 0.0, -1e300);
    set_acceleration(&t, 0.0, 0.0, 1e300);
    step(&t, 1);
    set_acceleration(&t, 0.0, 0.0, -0.5);
    set_force(&t, v, 0.05, 0.0, -0.1);
    step(&t, 2);
    step(&t, 1);
    release(&t);
}

typedef struct progress_state {
    int cancel_at; /* the increment after which the step stops; 0: never */
    int calls;
} progress_state;

static int progress(int done, int total, void *user)
{
    progress_state *p = user;
    p->calls++;
    printf("  progress %d/%d\n", done, total);
    return p->cancel_at > 0 && done == p->cancel_at;
}

/* A step cancelled at increment 2 of 4, then again at 1 of 3, then the same step uncancelled. */
static void run_cancel(const harness_case *c)
{
    tracked t;
    progress_state p = {0, 0};
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    def.progress = progress;
    def.progress_user = &p;
    if (!hang(&t, c->name, &sphere2, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step(&t, 2);
    set_force(&t, lowest_vertex(&sphere2), 0.1, 0.05, -0.1);
    p.cancel_at = 2;
    step(&t, 4);
    p.cancel_at = 1;
    step(&t, 3);
    p.cancel_at = 0;
    step(&t, 4);
    printf("  progress calls %d\n", p.calls);
    release(&t);
}

/* An allocator that counts and fails allocation number fail_at (1-based; 0: none). */
typedef struct counting {
    long calls, fail_at, live;
} counting;

static void *counting_alloc(size_t size, void *user)
{
    counting *s = user;
    void *p;
    if (++s->calls == s->fail_at) return NULL;
    p = malloc(size ? size : 1);
    if (p) s->live++;
    return p;
}

static void counting_free(void *ptr, void *user)
{
    counting *s = user;
    if (!ptr) return;
    s->live--;
    free(ptr);
}

/* A snapshot of what a failed call must leave as it was. */
typedef struct snapshot {
    uint64_t hash;
    double pressure, volume;
    double *x, *reactions, *contact;
} snapshot;

static void take_snapshot(const fbf_body *b, snapshot *s)
{
    const size_t n = 3 * (size_t)fbf_body_vertex_count(b);
    s->hash = fbf_body_state_hash(b);
    s->pressure = fbf_body_pressure(b);
    s->volume = fbf_body_volume(b);
    s->x = new_doubles(n), s->reactions = new_doubles(n), s->contact = new_doubles(n);
    fbf_body_get_positions(b, s->x);
    fbf_body_get_reactions(b, s->reactions);
    fbf_body_get_contact_forces(b, s->contact);
}

static void free_snapshot(snapshot *s)
{
    free(s->x), free(s->reactions), free(s->contact);
}

static int same_snapshot(const snapshot *a, const snapshot *b, size_t n)
{
    return a->hash == b->hash && memcmp(&a->pressure, &b->pressure, sizeof a->pressure) == 0 &&
           memcmp(&a->volume, &b->volume, sizeof a->volume) == 0 &&
           memcmp(a->x, b->x, n * sizeof *a->x) == 0 &&
           memcmp(a->reactions, b->reactions, n * sizeof *a->reactions) == 0 &&
           memcmp(a->contact, b->contact, n * sizeof *a->contact) == 0;
}

/* Steps with allocation k of the step failing, k = 1, 2, ... until the step succeeds (at most
 * 5000 tries): every failure must be FBF_E_NOMEM and leave the body as it was. Then the state
 * of the step that succeeded. */
static void step_through_failures(tracked *t, counting *s, int increments)
{
    snapshot before, after;
    const size_t n = 3 * (size_t)fbf_body_vertex_count(t->body);
    long k, failures = 0, not_nomem = 0, changed = 0;
    fbf_status st = FBF_E_NOMEM;
    take_snapshot(t->body, &before);
    for (k = 1; k <= 5000 && st != FBF_OK; k++) {
        s->fail_at = s->calls + k;
        st = fbf_body_step(t->body, increments);
        if (st == FBF_OK) break;
        failures++;
        not_nomem += st != FBF_E_NOMEM;
        if (failures == 1) printf("~ first failure: %s [%s]\n", fbf_status_string(st),
                                  fbf_body_last_error(t->body));
        take_snapshot(t->body, &after);
        changed += !same_snapshot(&before, &after, n);
        free_snapshot(&after);
    }
    s->fail_at = 0;
    printf("~ %s: %ld failing allocations\n", t->name, failures);
    printf("  %s: every failure FBF_E_NOMEM %s, body unchanged by every failure %s\n", t->name,
           not_nomem ? "no" : "yes", changed ? "no" : "yes");
    put_status("  the step that succeeded", st, t->body);
    put_state(t);
    free_snapshot(&before);
}

/* Create with allocation k failing, k = 1, 2, ... until it succeeds: every failure NOMEM with
 * nothing leaked; returns the body. */
static fbf_body *create_through_failures(const fbf_body_def *def, counting *s)
{
    fbf_body *b = NULL;
    char err[FBF_ERROR_SIZE];
    long k, failures = 0, bad = 0;
    fbf_status st = FBF_E_NOMEM;
    for (k = 1; k <= 5000 && st != FBF_OK; k++) {
        s->calls = 0, s->fail_at = k;
        st = fbf_body_create_ex(def, &b, err, sizeof err);
        if (st == FBF_OK) break;
        failures++;
        bad += st != FBF_E_NOMEM || s->live != 0 || b != NULL;
        if (failures <= 3) printf("~ create failure %ld: %s [%s]\n", k, fbf_status_string(st), err);
    }
    s->fail_at = 0;
    printf("~ create: %ld failing allocations\n", failures);
    printf("  create: every failure FBF_E_NOMEM with nothing leaked %s; then %s\n",
           bad ? "no" : "yes", fbf_status_string(st));
    return st == FBF_OK ? b : NULL;
}

/* Clone with allocation k failing until it succeeds. */
static fbf_body *clone_through_failures(fbf_body *b, counting *s)
{
    fbf_body *copy = NULL;
    long k, failures = 0, bad = 0;
    const long live = s->live;
    const uint64_t hash = fbf_body_state_hash(b);
    fbf_status st = FBF_E_NOMEM;
    for (k = 1; k <= 5000 && st != FBF_OK; k++) {
        s->fail_at = s->calls + k;
        st = fbf_body_clone(b, &copy);
        if (st == FBF_OK) break;
        failures++;
        bad += st != FBF_E_NOMEM || s->live != live || copy != NULL ||
               fbf_body_state_hash(b) != hash;
    }
    s->fail_at = 0;
    printf("~ clone: %ld failing allocations\n", failures);
    printf("  clone: every failure FBF_E_NOMEM, nothing leaked, original unchanged %s; then %s\n",
           bad ? "no" : "yes", fbf_status_string(st));
    return st == FBF_OK ? copy : NULL;
}

/* The body (through the counting allocator) made, stepped, cloned and stepped with failing
 * allocations; variant 1: a plate added and stepped against with failing allocations too. */
static void run_nomem(const harness_case *c)
{
    counting s = {0, 0, 0};
    fbf_allocator a;
    tracked t, copy;
    fbf_body_def def = mesh_def(&sphere1, c->mode, c->solver);
    const int v = lowest_vertex(&sphere1);
    a.alloc = counting_alloc, a.free = counting_free, a.user = &s;
    def.allocator = &a;
    def.refactor_iterations = 0; /* no factor kept from a failed step's history */
    memset(&t, 0, sizeof t);
    t.name = c->name;
    if (!(t.body = create_through_failures(&def, &s))) return;
    fix_top(&t, &sphere1, 0.1, FBF_AXIS_ALL);
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step_through_failures(&t, &s, 2);
    set_force(&t, v, 0.1, 0.0, -0.1);
    step_through_failures(&t, &s, 2);
    if (c->variant == 1) {
        const int id = add_plane(&t, -0.95, identity_rot, FBF_FRICTION_NONE);
        set_pose(&t, id, 0.0, 0.0, -0.85, identity_rot);
        step_through_failures(&t, &s, 2);
        step(&t, 1);
    } else {
        memset(&copy, 0, sizeof copy);
        copy.name = "clone";
        if ((copy.body = clone_through_failures(t.body, &s))) {
            set_force(&copy, v, -0.1, 0.0, -0.1);
            step_through_failures(&copy, &s, 2);
            release(&copy);
        }
    }
    step(&t, 1);
    release(&t);
    printf("  live blocks after destroy %ld\n", s.live);
}

/* ---------------------------------------------------------------------------------------------
 * Setters between steps, batches, reset, bad calls.
 */
static void run_setters(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    const double young[3] = {5.0, 4.0, 4.5}, bad_young[3] = {1.0, -1.0, 1.0};
    if (!hang(&t, c->name, &sphere2, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.5);
    set_force(&t, lowest_vertex(&sphere2), 0.05, 0.0, -0.05);
    step(&t, 2);
    call(&t, "set_young", fbf_body_set_young(t.body, young));
    call(&t, "set_young (negative)", fbf_body_set_young(t.body, bad_young));
    step(&t, 1);
    call(&t, "set_density 2", fbf_body_set_density(t.body, 2.0));
    step(&t, 2);
    call(&t, "set_surface_tension 0.2", fbf_body_set_surface_tension(t.body, 0.2));
    call(&t, "set_surface_tension -1", fbf_body_set_surface_tension(t.body, -1.0));
    step(&t, 1);
    call(&t, "set_volume 1.05 V0",
         fbf_body_set_volume(t.body, 1.05 * fbf_body_rest_volume(t.body)));
    step(&t, 2);
    call(&t, "set_volume 0", fbf_body_set_volume(t.body, 0.0));
    call(&t, "set_young (same)", fbf_body_set_young(t.body, young));
    call(&t, "set_density 0", fbf_body_set_density(t.body, 0.0));
    step(&t, 1);
    release(&t);
}

static void run_batches(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere2, c->mode, c->solver);
    int vertices[4], ring[6], k;
    double forces[12];
    const int bad_vertices[2] = {0, 100000};
    if (!hang(&t, c->name, &sphere2, &def)) return;
    for (k = 0; k < 4; k++) {
        vertices[k] = nearest_vertex(&sphere2, cos(1.5 * k), sin(1.5 * k), -0.3);
        forces[3 * k] = 0.02 * k, forces[3 * k + 1] = -0.01 * k, forces[3 * k + 2] = -0.05;
    }
    vertices[3] = vertices[1]; /* listed twice: the last force counts */
    call(&t, "set_forces", fbf_body_set_forces(t.body, 4, vertices, forces));
    call(&t, "set_forces (bad vertex)", fbf_body_set_forces(t.body, 2, bad_vertices, forces));
    step(&t, 2);
    for (k = 0; k < 6; k++) ring[k] = nearest_vertex(&sphere2, cos(k), sin(k), 0.0);
    call(&t, "fix_many", fbf_body_fix_many(t.body, 6, ring, FBF_AXIS_Z));
    set_acceleration(&t, 0.2, 0.0, -0.3);
    step(&t, 2);
    call(&t, "clear_forces", fbf_body_clear_forces(t.body));
    step(&t, 1);
    call(&t, "reset", fbf_body_reset(t.body));
    put_state(&t);
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step(&t, 2);
    release(&t);
}

/* Bad arguments: each refused with its message, the body unchanged. */
static void run_errors(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&sphere1, c->mode, c->solver);
    const double nan3[3] = {NAN, 0.0, 0.0}, ok3[3] = {0.0, 0.0, 0.1};
    fbf_tool_def td = fbf_default_tool_def();
    int id = -1;
    fbf_body *none = NULL;
    if (!create(&t, c->name, &def)) return;
    call(&t, "step (nothing fixed)", fbf_body_step(t.body, 1));
    fix_top(&t, &sphere1, 0.1, FBF_AXIS_ALL);
    call(&t, "step 0", fbf_body_step(t.body, 0));
    call(&t, "step 2000000", fbf_body_step(t.body, 2000000));
    call(&t, "set_force -1", fbf_body_set_force(t.body, -1, ok3));
    call(&t, "set_force nan", fbf_body_set_force(t.body, 0, nan3));
    call(&t, "set_acceleration nan", fbf_body_set_acceleration(t.body, nan3));
    call(&t, "fix 42", fbf_body_fix(t.body, 42, FBF_AXIS_ALL));
    call(&t, "fix axes 8", fbf_body_fix(t.body, 0, 8u));
    call(&t, "set_displacement free vertex", fbf_body_set_displacement(t.body, 1, ok3));
    call(&t, "set_tool_pose 3", fbf_body_set_tool_pose(t.body, 3, ok3, identity_rot));
    td.shape = FBF_TOOL_SPHERE, td.radius = -1.0;
    call(&t, "add_tool radius -1", fbf_body_add_tool(t.body, &td, &id));
    td.radius = 1.0, td.rotation[0] = 0.5;
    call(&t, "add_tool bad quaternion", fbf_body_add_tool(t.body, &td, &id));
    printf("  id %d\n", id);
    def.vertex_count = 3;
    printf("%s create 3 vertices: %s\n", t.name, fbf_status_string(fbf_body_create(&def, &none)));
    put_state(&t);
    step(&t, 1);
    release(&t);
}

/* The dome (a breast on the chest wall), base fixed, under the paper's whole scheme. */
static void run_dome(const harness_case *c)
{
    tracked t;
    fbf_body_def def = mesh_def(&dome, c->mode, c->solver);
    int i, count = 0;
    def.stepping = FBF_STEPPING_EULER, def.volume = FBF_VOLUME_PAPER, def.bc = FBF_BC_PENALTY;
    if (!create(&t, c->name, &def)) return;
    for (i = 0; i < dome.vertex_count; i++)
        if (dome.positions[3 * i + 2] == 0.0) {
            fbf_body_fix(t.body, i, FBF_AXIS_ALL);
            count++;
        }
    printf("%s fix the base: %d vertices\n", t.name, count);
    set_acceleration(&t, 0.0, -1.0, -0.5);
    step(&t, 10);
    set_acceleration(&t, 0.0, 1.0, -0.5);
    step(&t, 5);
    release(&t);
}

/* liver2 hung by its top tenth and squeezed between two plates along x, then released. */
static void run_liver2(const harness_case *c)
{
    static const double left_rot[4] = {0.0, 0.70710678118654752, 0.0, 0.70710678118654752};
    static const double right_rot[4] = {0.0, -0.70710678118654752, 0.0, 0.70710678118654752};
    tracked t;
    fbf_body_def def;
    double xlo = HUGE_VAL, xhi = -HUGE_VAL, w;
    int i, left, right;
    if (!have_liver2) {
        printf("liver2.obj: not read, skipped\n");
        return;
    }
    def = mesh_def(&liver2, c->mode, c->solver);
    if (!hang(&t, c->name, &liver2, &def)) return;
    for (i = 0; i < liver2.vertex_count; i++) {
        xlo = fmin(xlo, liver2.positions[3 * i]);
        xhi = fmax(xhi, liver2.positions[3 * i]);
    }
    w = xhi - xlo;
    left = add_plane(&t, 0.0, left_rot, FBF_FRICTION_NONE);
    right = add_plane(&t, 0.0, right_rot, FBF_FRICTION_NONE);
    set_pose(&t, left, xlo - 0.01 * w, 0.0, 0.0, left_rot);
    set_pose(&t, right, xhi + 0.01 * w, 0.0, 0.0, right_rot);
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step(&t, 1);
    set_pose(&t, left, xlo + 0.04 * w, 0.0, 0.0, left_rot);
    set_pose(&t, right, xhi - 0.04 * w, 0.0, 0.0, right_rot);
    step(&t, 2);
    set_pose(&t, left, xlo - 0.05 * w, 0.0, 0.0, left_rot);
    step(&t, 1);
    release(&t);
}

/* liver2 culled (concave: AUTO takes SPARSE), hung, under gravity and a drag on its lowest
 * vertex. */
static void run_liver2_culled(const harness_case *c)
{
    tracked t;
    fbf_body_def def;
    const int v = have_liver2 ? lowest_vertex(&liver2) : 0;
    if (!have_liver2) {
        printf("liver2.obj: not read, skipped\n");
        return;
    }
    def = mesh_def(&liver2, c->mode, c->solver);
    def.cull_concave = 1;
    if (!hang(&t, c->name, &liver2, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step(&t, 2);
    set_force(&t, v, 0.05, 0.0, -0.05);
    step(&t, 1);
    set_force(&t, v, 0.1, 0.02, -0.05);
    step(&t, 1);
    release(&t);
}

/* Meshes: the generators, check and repair, and a body's current shape as a mesh. */
static void put_mesh(const char *what, fbf_status st, const fbf_mesh *m)
{
    printf("%s: %s vertices %d triangles %d positions #%016llx triangles #%016llx\n", what,
           fbf_status_string(st), m->vertex_count, m->triangle_count,
           (unsigned long long)fnv1a(m->positions, 3 * (size_t)m->vertex_count * sizeof(double)),
           (unsigned long long)fnv1a(m->triangles, 3 * (size_t)m->triangle_count * sizeof(int)));
}

static void put_report(const char *what, fbf_status st, const fbf_mesh_report *r)
{
    printf("%s: %s counts %d %d %d %d %d %d %d %d %d %d %d %d %d volume %a first %d %d [%s]\n",
           what, fbf_status_string(st), r->vertex_count, r->triangle_count,
           r->nonfinite_vertices, r->bad_indices, r->repeated_vertex_triangles,
           r->degenerate_triangles, r->duplicate_triangles, r->unused_vertices,
           r->coincident_vertices, r->boundary_edges, r->nonmanifold_edges, r->misoriented_edges,
           r->components, r->volume, r->first_problem_triangle, r->first_problem_vertex,
           r->message);
}

/* A broken icosphere (a triangle naming a vertex twice, two vertices 1e-12 apart) checked and
 * repaired. */
static void check_and_repair(void)
{
    fbf_mesh m, fixed;
    fbf_mesh_report r;
    fbf_status st = fbf_mesh_icosphere(1, 1.0, NULL, &m);
    m.triangles[0] = m.triangles[1];
    m.positions[3] = m.positions[0] + 1e-12;
    put_report("check broken", fbf_mesh_check(&m, 1e-9, &r), &r);
    st = fbf_mesh_repair(&m, 1e-9, NULL, &fixed, &r);
    put_mesh("repair broken", st, &fixed);
    put_report("after repair", st, &r);
    fbf_mesh_free(&fixed);
    fbf_mesh_free(&m);
}

static void run_meshes(const harness_case *c)
{
    fbf_mesh m;
    fbf_mesh_report r;
    tracked t;
    fbf_body_def def;
    fbf_status st = fbf_mesh_octahedron(1.5, NULL, &m);
    put_mesh("octahedron", st, &m);
    fbf_mesh_free(&m);
    st = fbf_mesh_icosahedron(0.5, NULL, &m);
    put_mesh("icosahedron", st, &m);
    fbf_mesh_free(&m);
    put_mesh("icosphere(2)", FBF_OK, &sphere2);
    put_mesh("torus", FBF_OK, &torus);
    put_mesh("dome", FBF_OK, &dome);
    if (have_liver2) put_mesh("liver2", FBF_OK, &liver2);
    put_report("check torus", fbf_mesh_check(&torus, 0.0, &r), &r);
    check_and_repair();
    def = mesh_def(&sphere1, c->mode, c->solver);
    if (!hang(&t, c->name, &sphere1, &def)) return;
    set_acceleration(&t, 0.0, 0.0, -0.5);
    step(&t, 1);
    st = fbf_body_to_mesh(t.body, NULL, &m);
    put_mesh("to_mesh", st, &m);
    fbf_mesh_free(&m);
    release(&t);
}

/* ---------------------------------------------------------------------------------------------
 * The table.
 */
#define LIN FBF_MODE_LINEAR
#define NONLIN FBF_MODE_NONLINEAR
static const harness_case cases[] = {
    {"solver_auto_linear", run_solver, FBF_SOLVER_AUTO, LIN, 0},
    {"solver_auto_nonlinear", run_solver, FBF_SOLVER_AUTO, NONLIN, 0},
    {"solver_dense_lu_linear", run_solver, FBF_SOLVER_DENSE_LU, LIN, 0},
    {"solver_dense_lu_nonlinear", run_solver, FBF_SOLVER_DENSE_LU, NONLIN, 0},
    {"solver_block_linear", run_solver, FBF_SOLVER_BLOCK, LIN, 0},
    {"solver_block_nonlinear", run_solver, FBF_SOLVER_BLOCK, NONLIN, 0},
    {"solver_sparse_linear", run_solver, FBF_SOLVER_SPARSE, LIN, 0},
    {"solver_sparse_nonlinear", run_solver, FBF_SOLVER_SPARSE, NONLIN, 0},
    {"solver_sparse_lu_linear", run_solver, FBF_SOLVER_SPARSE_LU, LIN, 0},
    {"solver_sparse_lu_nonlinear", run_solver, FBF_SOLVER_SPARSE_LU, NONLIN, 0},
    {"euler_linear", run_scheme, FBF_SOLVER_AUTO, LIN, 0},
    {"euler_nonlinear", run_scheme, FBF_SOLVER_AUTO, NONLIN, 0},
    {"volume_paper_linear", run_scheme, FBF_SOLVER_AUTO, LIN, 1},
    {"volume_paper_nonlinear", run_scheme, FBF_SOLVER_AUTO, NONLIN, 1},
    {"paper_scheme_linear_dense_lu", run_scheme, FBF_SOLVER_DENSE_LU, LIN, 2},
    {"paper_scheme_nonlinear", run_scheme, FBF_SOLVER_AUTO, NONLIN, 2},
    {"penalty_linear", run_scheme, FBF_SOLVER_AUTO, LIN, 3},
    {"penalty_nonlinear", run_scheme, FBF_SOLVER_AUTO, NONLIN, 3},
    {"penalty_sparse_lu_linear", run_scheme, FBF_SOLVER_SPARSE_LU, LIN, 3},
    {"anisotropic_linear", run_scheme, FBF_SOLVER_BLOCK, LIN, 4},
    {"anisotropic_nonlinear", run_scheme, FBF_SOLVER_BLOCK, NONLIN, 4},
    {"anisotropic_sparse_nonlinear", run_scheme, FBF_SOLVER_SPARSE, NONLIN, 4},
    {"tolerance_nonlinear", run_tolerance, FBF_SOLVER_AUTO, NONLIN, 0},
    {"tolerance_linear_euler", run_tolerance, FBF_SOLVER_AUTO, LIN, 1},
    {"torus_cull_linear", run_torus, FBF_SOLVER_AUTO, LIN, 0},
    {"torus_recull_nonlinear", run_torus, FBF_SOLVER_AUTO, NONLIN, 1},
    {"torus_recull_nonlinear_block", run_torus, FBF_SOLVER_BLOCK, NONLIN, 1},
    {"cutoff_linear", run_cutoff, FBF_SOLVER_AUTO, LIN, 0},
    {"cutoff_nonlinear_block", run_cutoff, FBF_SOLVER_BLOCK, NONLIN, 0},
    {"young_law_nonlinear", run_young_law, FBF_SOLVER_AUTO, NONLIN, 0},
    {"displacement_linear", run_displacement, FBF_SOLVER_AUTO, LIN, 0},
    {"displacement_nonlinear", run_displacement, FBF_SOLVER_AUTO, NONLIN, 0},
    {"displacement_penalty_linear", run_displacement, FBF_SOLVER_AUTO, LIN, 1},
    {"drag_linear_columns", run_drag, FBF_SOLVER_AUTO, LIN, 0},
    {"drag_linear_small_cache", run_drag, FBF_SOLVER_AUTO, LIN, 1},
    {"drag_nonlinear_cg", run_drag, FBF_SOLVER_AUTO, NONLIN, 0},
    {"fixes_after_factor_linear", run_fixes_after_factor, FBF_SOLVER_AUTO, LIN, 0},
    {"fixes_after_factor_nonlinear", run_fixes_after_factor, FBF_SOLVER_AUTO, NONLIN, 0},
    {"unfix_refix_linear", run_unfix_refix, FBF_SOLVER_AUTO, LIN, 0},
    {"unfix_refix_nonlinear", run_unfix_refix, FBF_SOLVER_AUTO, NONLIN, 0},
    {"refactor_linear", run_refactor, FBF_SOLVER_AUTO, LIN, 0},
    {"refactor_nonlinear", run_refactor, FBF_SOLVER_AUTO, NONLIN, 0},
    {"plates_dense_lu_linear", run_plates, FBF_SOLVER_DENSE_LU, LIN, 0},
    {"plates_block_nonlinear", run_plates, FBF_SOLVER_BLOCK, NONLIN, 0},
    {"plates_sparse_linear", run_plates, FBF_SOLVER_SPARSE, LIN, 0},
    {"plates_sparse_lu_nonlinear_paper", run_plates, FBF_SOLVER_SPARSE_LU, NONLIN, 1},
    {"tool_sphere_linear", run_ball, FBF_SOLVER_AUTO, LIN, 0},
    {"tool_sphere_nonlinear", run_ball, FBF_SOLVER_AUTO, NONLIN, 0},
    {"tool_support_ball_linear", run_ball, FBF_SOLVER_AUTO, LIN, 1},
    {"tool_box_linear", run_box, FBF_SOLVER_AUTO, LIN, 0},
    {"tool_box_nonlinear", run_box, FBF_SOLVER_AUTO, NONLIN, 0},
    {"tool_hull_linear", run_box, FBF_SOLVER_AUTO, LIN, 1},
    {"tool_support_box_nonlinear", run_box, FBF_SOLVER_AUTO, NONLIN, 2},
    {"tool_slide_linear", run_slide, FBF_SOLVER_AUTO, LIN, 0},
    {"tool_stick_linear", run_slide, FBF_SOLVER_AUTO, LIN, 1},
    {"tool_stick_nonlinear", run_slide, FBF_SOLVER_AUTO, NONLIN, 1},
    {"tool_remove_linear", run_remove_tool, FBF_SOLVER_AUTO, LIN, 0},
    {"tool_remove_nonlinear", run_remove_tool, FBF_SOLVER_AUTO, NONLIN, 0},
    {"tool_pin_linear", run_pin, FBF_SOLVER_AUTO, LIN, 0},
    {"tool_pin_nonlinear", run_pin, FBF_SOLVER_AUTO, NONLIN, 0},
    {"clone_block_linear", run_clone, FBF_SOLVER_BLOCK, LIN, 0},
    {"clone_block_linear_unfix", run_clone, FBF_SOLVER_BLOCK, LIN, 1},
    {"clone_block_linear_original_gone", run_clone, FBF_SOLVER_BLOCK, LIN, 2},
    {"clone_block_nonlinear", run_clone, FBF_SOLVER_BLOCK, NONLIN, 0},
    {"clone_sparse_linear", run_clone, FBF_SOLVER_SPARSE, LIN, 0},
    {"clone_dense_lu_nonlinear", run_clone, FBF_SOLVER_DENSE_LU, NONLIN, 0},
    {"clone_after_tools_linear", run_clone_tools, FBF_SOLVER_BLOCK, LIN, 0},
    {"fail_diverge_linear", run_diverge, FBF_SOLVER_AUTO, LIN, 0},
    {"fail_diverge_nonlinear", run_diverge, FBF_SOLVER_AUTO, NONLIN, 0},
    {"fail_cancel_linear", run_cancel, FBF_SOLVER_AUTO, LIN, 0},
    {"fail_cancel_nonlinear", run_cancel, FBF_SOLVER_AUTO, NONLIN, 0},
    {"fail_cancel_sparse_lu_nonlinear", run_cancel, FBF_SOLVER_SPARSE_LU, NONLIN, 0},
    {"fail_nomem_linear", run_nomem, FBF_SOLVER_AUTO, LIN, 0},
    {"fail_nomem_nonlinear", run_nomem, FBF_SOLVER_BLOCK, NONLIN, 0},
    {"fail_nomem_tool_linear", run_nomem, FBF_SOLVER_AUTO, LIN, 1},
    {"setters_linear", run_setters, FBF_SOLVER_AUTO, LIN, 0},
    {"setters_nonlinear", run_setters, FBF_SOLVER_AUTO, NONLIN, 0},
    {"batches_reset_linear", run_batches, FBF_SOLVER_AUTO, LIN, 0},
    {"batches_reset_nonlinear", run_batches, FBF_SOLVER_AUTO, NONLIN, 0},
    {"errors", run_errors, FBF_SOLVER_AUTO, LIN, 0},
    {"dome_paper_scheme", run_dome, FBF_SOLVER_AUTO, LIN, 0},
    {"meshes", run_meshes, FBF_SOLVER_AUTO, LIN, 0},
    {"liver2_squeeze_linear", run_liver2, FBF_SOLVER_BLOCK, LIN, 0},
    {"liver2_squeeze_nonlinear", run_liver2, FBF_SOLVER_BLOCK, NONLIN, 0},
    {"liver2_culled_drag_linear", run_liver2_culled, FBF_SOLVER_AUTO, LIN, 0},
};
#define CASE_COUNT ((int)(sizeof cases / sizeof cases[0]))

int main(int argc, char **argv)
{
    const char *filter = argc > 1 ? argv[1] : NULL;
    const clock_t start = clock();
    int k, run = 0;
    if (filter && strcmp(filter, "--list") == 0) {
        for (k = 0; k < CASE_COUNT; k++) printf("%s\n", cases[k].name);
        return 0;
    }
    printf("~ library %s\n", fbf_version_string());
    make_meshes();
    for (k = 0; k < CASE_COUNT; k++) {
        if (filter && !strstr(cases[k].name, filter)) continue;
        printf("=== case %s\n", cases[k].name);
        cases[k].run(&cases[k]);
        printf("=== end %s\n", cases[k].name);
        fflush(stdout);
        run++;
    }
    printf("cases: %d\n", run);
    free_meshes();
    fprintf(stderr, "fbf-bitwise: %d cases in %.1f s (CPU)\n", run,
            (double)(clock() - start) / CLOCKS_PER_SEC);
    return 0;
}
