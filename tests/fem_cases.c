/* The validation cases (tests/fem_cases.h): the FEM references of validation/data (computed by
 * validation/fem, scikit-fem's axisymmetric Taylor-Hood P2-P1 elements) against the library's
 * two models on the same problems: E = 1 (the fibers' Y = 1), nu = 0.5, R = 1, gravity loads
 * small enough (rho g = 1e-3) that linear mode's answer is the linear one, the linearised volume
 * row (FBF_VOLUME_PAPER: linear elasticity's incompressibility, as the FEM's). */
#define _POSIX_C_SOURCE 200809L

#include "fem_cases.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define LOAD 1e-3

static const char *const names[FEM_CASE_COUNT] = {
    "sphere hung by its cap: bottom u_z",      "prolate (a 0.8, c 1.5625) hung: bottom u_z",
    "oblate (a 1.25, c 0.64) hung: bottom u_z", "dome h = 1 under gravity: apex u_z",
    "dome h = 0.6 under gravity: apex u_z",    "dome under a paddle, delta/h = 0.1: force",
    "sphere between plates, delta/R = 0.02: force", "sphere between plates, delta/R = 0.1: force",
    "sphere between plates, delta/R = 0.2: force", "sphere between plates: exponent 0.05-0.2",
    "dome under a paddle: exponent 0.05-0.2"};

const char *fem_case_name(fem_case c) { return c < FEM_CASE_COUNT ? names[c] : "?"; }

int fem_case_is_exponent(fem_case c)
{
    return c == FEM_PLATES_EXPONENT || c == FEM_DOME_EXPONENT;
}

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ---------------------------------------------------------------------------------------------
 * The references.
 */

static FILE *open_data(const char *file)
{
    const char *dir = getenv("FBF_VALIDATION_DATA");
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir && *dir ? dir : "validation/data", file);
    return fopen(path, "r");
}

/* The finest mesh's value of the file's "# KEY ... u_z = a, b, c" line. */
static int key_value(const char *file, double *out)
{
    FILE *f = open_data(file);
    char line[1024];
    int found = 0;
    if (!f) return 0;
    while (!found && fgets(line, sizeof line, f)) {
        char *p = strstr(line, "u_z = "), *last;
        if (strncmp(line, "# KEY", 5) != 0 || !p) continue;
        last = strrchr(p, ',');
        *out = strtod(last ? last + 1 : p + 6, NULL);
        found = 1;
    }
    fclose(f);
    return found;
}

/* F at delta from the file's rows "delta,F,...". */
static int force_at(const char *file, double delta, double *out)
{
    FILE *f = open_data(file);
    char line[1024];
    int found = 0;
    if (!f) return 0;
    while (!found && fgets(line, sizeof line, f)) {
        char *end;
        const double d = strtod(line, &end);
        if (line[0] == '#' || end == line || *end != ',') continue;
        if (fabs(d - delta) < 1e-9) {
            *out = strtod(end + 1, NULL);
            found = 1;
        }
    }
    fclose(f);
    return found;
}

static int reference(fem_case c, double *out)
{
    double lo, hi;
    switch (c) {
    case FEM_SPHERE_HUNG: return key_value("sphere_hung.csv", out);
    case FEM_PROLATE_HUNG: return key_value("prolate_hung.csv", out);
    case FEM_OBLATE_HUNG: return key_value("oblate_hung.csv", out);
    case FEM_DOME_GRAVITY: return key_value("dome_gravity_h1.csv", out);
    case FEM_DOME_FLAT: return key_value("dome_gravity_h0.6.csv", out);
    case FEM_DOME_PADDLE: return force_at("dome_paddle.csv", 0.1, out);
    case FEM_PLATES_02: return force_at("sphere_plates.csv", 0.02, out);
    case FEM_PLATES_10: return force_at("sphere_plates.csv", 0.1, out);
    case FEM_PLATES_20: return force_at("sphere_plates.csv", 0.2, out);
    case FEM_PLATES_EXPONENT:
    case FEM_DOME_EXPONENT: {
        const char *file = c == FEM_PLATES_EXPONENT ? "sphere_plates.csv" : "dome_paddle.csv";
        if (!force_at(file, 0.05, &lo) || !force_at(file, 0.2, &hi)) return 0;
        *out = log(hi / lo) / log(4.0);
        return 1;
    }
    default: return 0;
    }
}

/* ---------------------------------------------------------------------------------------------
 * The library's side.
 */

static fbf_status make_body(const fbf_mesh *m, fbf_model model, fbf_body **b, char *err,
                            size_t size)
{
    fbf_body_def def = fbf_default_body_def();
    def.vertex_count = m->vertex_count;
    def.positions = m->positions;
    def.triangle_count = m->triangle_count;
    def.triangles = m->triangles;
    def.model = model;
    def.elastic_modulus = 1.0; /* and young = 1: the fibers with Y = E */
    def.density = LOAD;
    def.volume = FBF_VOLUME_PAPER;
    return fbf_body_create_ex(&def, b, err, size);
}

/* The mesh of a case: the icosphere scaled to the ellipsoid, or the dome. */
static fbf_status case_mesh(fem_case c, fem_level level, fbf_mesh *m, double *height)
{
    const int sub = level == FEM_FINE ? 4 : 3;
    double a = 1.0, cz = 1.0;
    fbf_status st;
    int i;
    if (c == FEM_DOME_GRAVITY || c == FEM_DOME_FLAT || c == FEM_DOME_PADDLE ||
        c == FEM_DOME_EXPONENT) {
        *height = c == FEM_DOME_FLAT ? 0.6 : 1.0;
        return level == FEM_FINE ? fbf_mesh_dome(60, 20, 1.0, *height, NULL, m)
                                 : fbf_mesh_dome(30, 10, 1.0, *height, NULL, m);
    }
    if (c == FEM_PROLATE_HUNG) a = 0.8, cz = 1.5625;
    if (c == FEM_OBLATE_HUNG) a = 1.25, cz = 0.64;
    *height = cz;
    if ((st = fbf_mesh_icosphere(sub, 1.0, NULL, m)) != FBF_OK) return st;
    for (i = 0; i < m->vertex_count; i++) {
        m->positions[3 * i] *= a;
        m->positions[3 * i + 1] *= a;
        m->positions[3 * i + 2] *= cz;
    }
    return FBF_OK;
}

/* Hung ellipsoids and domes under gravity: the displacement u_z per unit rho g at the bottom
 * pole (hung: the cap z >= 0.8 c fixed, gravity -z) or at the apex (dome: the base fixed,
 * gravity +z). */
static fbf_status gravity_case(fem_case c, fbf_body *b, const fbf_mesh *m, double height,
                               double *value)
{
    const int dome = c == FEM_DOME_GRAVITY || c == FEM_DOME_FLAT;
    const double g[3] = {0.0, 0.0, dome ? 1.0 : -1.0};
    double *u = calloc(3 * (size_t)m->vertex_count, sizeof *u);
    int i, probe = 0;
    fbf_status st = u ? FBF_OK : FBF_E_NOMEM;
    for (i = 0; st == FBF_OK && i < m->vertex_count; i++) {
        const double z = m->positions[3 * i + 2];
        if (dome ? z == 0.0 : z >= 0.8 * height - 1e-12) st = fbf_body_fix(b, i, FBF_AXIS_ALL);
        if (dome ? z > m->positions[3 * probe + 2] : z < m->positions[3 * probe + 2]) probe = i;
    }
    if (st == FBF_OK) st = fbf_body_set_acceleration(b, g);
    if (st == FBF_OK) st = fbf_body_step(b, 1);
    if (st == FBF_OK) st = fbf_body_get_displacements(b, u);
    if (st == FBF_OK) *value = u[3 * probe + 2] / LOAD;
    free(u);
    return st;
}

/* A plane tool whose solid is z >= at (flip: z <= at). */
static fbf_status plane(fbf_body *b, double at, int flip, int *id)
{
    fbf_tool_def td = fbf_default_tool_def();
    td.position[2] = at;
    td.rotation[0] = flip ? 0.0 : 1.0;
    td.rotation[3] = flip ? 1.0 : 0.0;
    return fbf_body_add_tool(b, &td, id);
}

static fbf_status move_plane(fbf_body *b, int id, double at, int flip)
{
    const double p[3] = {0.0, 0.0, at}, up[4] = {1.0, 0.0, 0.0, 0.0}, down[4] = {0, 0, 0, 1.0};
    return fbf_body_set_tool_pose(b, id, p, flip ? down : up);
}

/* Forces F[k] on the upper tool at delta[k], 0.02, 0.05, 0.1, 0.2: the sphere between two
 * plates z = +-(1 - delta / 2), held by its symmetry planes (vertices on x = 0 in x, on y = 0 in
 * y), or the dome's base fixed under a paddle z = h - delta. */
static const double deltas[4] = {0.02, 0.05, 0.1, 0.2};

static fbf_status contact_case(int dome, fbf_body *b, const fbf_mesh *m, double height,
                               double F[4])
{
    int i, k, top = -1, bottom = -1;
    fbf_status st = FBF_OK;
    for (i = 0; st == FBF_OK && i < m->vertex_count; i++) {
        const double *p = m->positions + 3 * i;
        const unsigned axes = dome ? (p[2] == 0.0 ? FBF_AXIS_ALL : 0u)
                                   : (fabs(p[0]) < 1e-12 ? FBF_AXIS_X : 0u) |
                                         (fabs(p[1]) < 1e-12 ? FBF_AXIS_Y : 0u);
        if (axes) st = fbf_body_fix(b, i, axes);
    }
    if (st == FBF_OK) st = fbf_body_set_density(b, 0.0);
    if (st == FBF_OK) st = plane(b, height, 0, &top);
    if (st == FBF_OK && !dome) st = plane(b, -1.0, 1, &bottom);
    for (k = 0; st == FBF_OK && k < 4; k++) {
        fbf_tool_contact c;
        const double d = dome ? deltas[k] : deltas[k] / 2;
        st = move_plane(b, top, height - d, 0);
        if (st == FBF_OK && !dome) st = move_plane(b, bottom, -1.0 + d, 1);
        if (st == FBF_OK) st = fbf_body_step(b, 1);
        if (st == FBF_OK) st = fbf_body_get_tool_contact(b, top, &c);
        if (st == FBF_OK) F[k] = c.force[2];
    }
    return st;
}

/* The contact runs are shared by their rows (a process's cache: one run per model and level). */
typedef struct contact_run {
    int done;
    fbf_status st;
    double F[4], seconds;
    int vertices;
    char note[96];
} contact_run;

static contact_run runs[2][2][2]; /* [dome][model][level] */

static fbf_status run_once(fem_case c, fbf_model model, fem_level level, double *value,
                           int *vertices, char *note, size_t size)
{
    fbf_mesh m;
    fbf_body *b = NULL;
    double height = 1.0;
    fbf_status st = case_mesh(c, level, &m, &height);
    if (st != FBF_OK) {
        snprintf(note, size, "mesh: %s", fbf_status_string(st));
        return st;
    }
    *vertices = m.vertex_count;
    if ((st = make_body(&m, model, &b, note, size)) == FBF_OK) {
        st = gravity_case(c, b, &m, height, value);
        if (st != FBF_OK) snprintf(note, size, "%s", fbf_body_get_last_error(b));
    }
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return st;
}

static contact_run *contact_of(fem_case c, fbf_model model, fem_level level)
{
    const int dome = c == FEM_DOME_PADDLE || c == FEM_DOME_EXPONENT;
    contact_run *r = &runs[dome][model == FBF_MODEL_ELASTIC][level == FEM_FINE];
    fbf_mesh m;
    fbf_body *b = NULL;
    double height = 1.0, t0 = seconds();
    if (r->done) return r;
    r->done = 1;
    if ((r->st = case_mesh(c, level, &m, &height)) != FBF_OK) return r;
    r->vertices = m.vertex_count;
    if ((r->st = make_body(&m, model, &b, r->note, sizeof r->note)) == FBF_OK) {
        r->st = contact_case(dome, b, &m, height, r->F);
        if (r->st != FBF_OK) snprintf(r->note, sizeof r->note, "%s", fbf_body_get_last_error(b));
    }
    r->seconds = seconds() - t0;
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
    return r;
}

static double contact_value(fem_case c, const contact_run *r)
{
    switch (c) {
    case FEM_PLATES_02: return r->F[0];
    case FEM_PLATES_10:
    case FEM_DOME_PADDLE: return r->F[2];
    case FEM_PLATES_20: return r->F[3];
    default: return log(r->F[3] / r->F[1]) / log(4.0); /* the exponents */
    }
}

fbf_status fem_run(fem_case c, fbf_model model, fem_level level, fem_result *out)
{
    const double t0 = seconds();
    fbf_status st;
    memset(out, 0, sizeof *out);
    if (c >= FEM_CASE_COUNT) return FBF_E_INVALID_ARGUMENT;
    if (!reference(c, &out->reference)) {
        snprintf(out->note, sizeof out->note, "no reference in validation/data");
        return FBF_E_IO;
    }
    if (c >= FEM_DOME_PADDLE) {
        const contact_run *r = contact_of(c, model, level);
        st = r->st;
        out->vertices = r->vertices;
        out->seconds = r->seconds;
        snprintf(out->note, sizeof out->note, "%s", r->note);
        if (st == FBF_OK) out->value = contact_value(c, r);
    } else {
        st = run_once(c, model, level, &out->value, &out->vertices, out->note,
                      sizeof out->note);
        out->seconds = seconds() - t0;
    }
    if (st == FBF_OK)
        out->error = fem_case_is_exponent(c) ? out->value - out->reference
                                             : out->value / out->reference - 1.0;
    return st;
}

/* ---------------------------------------------------------------------------------------------
 * The table.
 */

static void cell(fem_case c, const fem_result *r, fbf_status st)
{
    if (st != FBF_OK) {
        printf(" %s |", fbf_status_string(st));
        return;
    }
    if (fem_case_is_exponent(c))
        printf(" %.3f (%+.3f) |", r->value, r->error);
    else
        printf(" %.5g (%+.1f %%) |", r->value, 100.0 * r->error);
}

int fem_print_table(int fine)
{
    int c, level, failed = 0;
    printf("| case | FEM | elastic, coarse | elastic, fine | fibers Y = E, coarse | "
           "Y/E that matches |\n| --- | ---: | ---: | ---: | ---: | ---: |\n");
    for (c = 0; c < FEM_CASE_COUNT; c++) {
        fem_result e[2], f;
        fbf_status se[2] = {FBF_OK, FBF_OK}, sf;
        for (level = 0; level < 2; level++)
            if (level == 0 || fine) se[level] = fem_run((fem_case)c, FBF_MODEL_ELASTIC,
                                                          (fem_level)level, &e[level]);
        sf = fem_run((fem_case)c, FBF_MODEL_FIBERS, FEM_COARSE, &f);
        printf("| %s | %.5g |", names[c], e[0].reference);
        cell((fem_case)c, &e[0], se[0]);
        if (fine)
            cell((fem_case)c, &e[1], se[1]);
        else
            printf(" - |");
        cell((fem_case)c, &f, sf);
        /* linear: a displacement goes as 1 / Y, a force at a given approach as Y */
        if (sf == FBF_OK && !fem_case_is_exponent((fem_case)c))
            printf(" %.2f |\n", c >= FEM_DOME_PADDLE ? f.reference / f.value : f.value / f.reference);
        else
            printf(" - |\n");
        failed |= se[0] != FBF_OK || (fine && se[1] != FBF_OK) || sf != FBF_OK;
        fflush(stdout);
    }
    printf("\n(vertices: coarse %d / %d, fine %d / %d for the spheres / domes)\n", 642, 572,
           2562, 2342);
    return failed;
}
