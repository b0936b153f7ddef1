/* Reads back the legacy .vtk that `fiberfluid run --format vtk` wrote (a minimal reader of its
 * UNSTRUCTURED_GRID; the body's numbers as field data, no cell data) and compares it
 * with the same case run here through the API: the same library, so the displacements, fixes,
 * positions, contact forces, reactions, pressure and volume must be equal bit for bit (the file
 * has %.17g).
 *
 * The cases (tests/cli/run.sh runs the command line on them):
 *   hang:   fiberfluid run --mesh MESH --fix 'z>15.6' --young 30 --surface-tension 3 \
 *               --gravity 0,0,-10 --steps 10
 *           the vertices with z > 15.6 fixed in all axes, and for s = 1..10 the acceleration
 *           (0, 0, -10) * s / 10 reached in one increment each;
 *   plates: fiberfluid run MESH --young 30 --surface-tension 3 --fix 'nearest:0,0,15:xy' \
 *               --tool 'plane:z=min' --tool 'plane:z=max+0.01' --tool-move 0,0,-0.3 --steps 6
 *           the vertex nearest (0, 0, 15) fixed in x and y, a plate under the mesh (normal +z,
 *           at its lowest z) and one over it (normal -z, 0.01 above its highest z) moved by
 *           (0, 0, -0.3) * s / 6 before step s = 1..6, one increment each: the contact forces
 *           and the reactions are not zero.
 *
 * With HISTORY.csv (the run's --csv), also the per-step history computed here from the API
 * with the schema's operations (docs/cli.md), every cell ==.
 *
 * Usage: vtk_check FILE.vtk MESH.obj [hang|plates [HISTORY.csv]] (hang). Exit 0 when everything
 * agrees, 1 otherwise. */
#include <fiberfluid.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FIX_Z 15.6
#define PLATE_STEPS 6
#define HANG_STEPS 10

typedef struct vtk {
    int n, nt, steps_field, cell_data;
    double pressure, volume, volume_ratio;
    double *points, *displacement, *contact, *reaction;
    int *fixed;
} vtk;

/* ---- the reader ------------------------------------------------------------------------------ */

static int token(FILE *in, char *buf)
{
    return fscanf(in, "%255s", buf) == 1;
}

static int read_doubles(FILE *in, int count, double *out)
{
    int i;
    for (i = 0; i < count; i++)
        if (fscanf(in, "%lf", out + i) != 1) return -1;
    return 0;
}

/* FIELD FieldData k, then k arrays "name components tuples type" and their values. */
static int read_field(FILE *in, vtk *v)
{
    char name[256], type[256];
    int k, arrays, comps, tuples;
    if (fscanf(in, "%255s %d", name, &arrays) != 2) return -1;
    for (k = 0; k < arrays; k++) {
        double value;
        if (fscanf(in, "%255s %d %d %255s", name, &comps, &tuples, type) != 4) return -1;
        if (comps != 1 || tuples != 1 || read_doubles(in, 1, &value)) return -1;
        if (!strcmp(name, "pressure")) v->pressure = value;
        else if (!strcmp(name, "volume")) v->volume = value;
        else if (!strcmp(name, "volume_ratio")) v->volume_ratio = value;
        else if (!strcmp(name, "steps")) v->steps_field = (int)value;
    }
    return 0;
}

static double *vectors_named(vtk *v, const char *name)
{
    return !strcmp(name, "displacement") ? v->displacement
         : !strcmp(name, "contact_force") ? v->contact
         : !strcmp(name, "reaction") ? v->reaction : NULL;
}

static int read_vectors(FILE *in, vtk *v)
{
    char name[256], type[256];
    double *into, *skip;
    int rc;
    if (fscanf(in, "%255s %255s", name, type) != 2 || v->n <= 0) return -1;
    if ((into = vectors_named(v, name))) return read_doubles(in, 3 * v->n, into);
    if (!(skip = malloc(sizeof *skip * 3 * (size_t)v->n))) return -1;
    rc = read_doubles(in, 3 * v->n, skip);
    free(skip);
    return rc;
}

/* SCALARS name type 1, LOOKUP_TABLE default, then count values. */
static int read_scalars(FILE *in, vtk *v, int cells)
{
    char name[256], type[256], table[256], def[256];
    int i, comps;
    if (fscanf(in, "%255s %255s %d %255s %255s", name, type, &comps, table, def) != 5) return -1;
    for (i = 0; i < (cells ? v->nt : v->n); i++) {
        double x;
        if (read_doubles(in, 1, &x)) return -1;
        if (!cells && !strcmp(name, "fixed")) v->fixed[i] = (int)x;
    }
    return 0;
}

static int allocate(vtk *v)
{
    const size_t n = 3 * (size_t)v->n;
    v->points = malloc(sizeof *v->points * n);
    v->displacement = malloc(sizeof *v->displacement * n);
    v->contact = malloc(sizeof *v->contact * n);
    v->reaction = malloc(sizeof *v->reaction * n);
    v->fixed = malloc(sizeof *v->fixed * (size_t)v->n);
    size_t i;
    if (!(v->points && v->displacement && v->contact && v->reaction && v->fixed)) return -1;
    for (i = 0; i < n; i++) /* a column the file lacks then differs from anything */
        v->displacement[i] = v->contact[i] = v->reaction[i] = NAN;
    return 0;
}

static int read_body(FILE *in, vtk *v)
{
    char t[256], type[256];
    int cells = 0, size, i, x;
    while (token(in, t)) {
        if (!strcmp(t, "FIELD")) {
            if (read_field(in, v)) return -1;
        } else if (!strcmp(t, "POINTS")) {
            if (fscanf(in, "%d %255s", &v->n, type) != 2 || v->n <= 0 || allocate(v) ||
                read_doubles(in, 3 * v->n, v->points))
                return -1;
        } else if (!strcmp(t, "CELLS")) {
            if (fscanf(in, "%d %d", &v->nt, &size) != 2) return -1;
            for (i = 0; i < size; i++)
                if (fscanf(in, "%d", &x) != 1) return -1;
        } else if (!strcmp(t, "CELL_TYPES")) { /* all 5, triangles */
            if (fscanf(in, "%d", &size) != 1 || size != v->nt) return -1;
            for (i = 0; i < size; i++)
                if (fscanf(in, "%d", &x) != 1 || x != 5) return -1;
        } else if (!strcmp(t, "POINT_DATA") || !strcmp(t, "CELL_DATA")) {
            cells = t[0] == 'C';
            v->cell_data = v->cell_data || cells;
            if (fscanf(in, "%d", &x) != 1 || x != (cells ? v->nt : v->n)) return -1;
        } else if (!strcmp(t, "VECTORS")) {
            if (read_vectors(in, v)) return -1;
        } else if (!strcmp(t, "SCALARS")) {
            if (read_scalars(in, v, cells)) return -1;
        } else {
            fprintf(stderr, "vtk_check: unexpected '%s'\n", t);
            return -1;
        }
    }
    return 0;
}

static int read_vtk(const char *path, vtk *v)
{
    char line[512];
    FILE *in = fopen(path, "r");
    int rc = -1;
    memset(v, 0, sizeof *v);
    v->pressure = v->volume = v->volume_ratio = NAN;
    if (!in) return -1;
    if (fgets(line, sizeof line, in) && !strncmp(line, "# vtk DataFile Version", 22) &&
        fgets(line, sizeof line, in) && fgets(line, sizeof line, in) &&
        !strncmp(line, "ASCII", 5) && fgets(line, sizeof line, in) &&
        !strncmp(line, "DATASET UNSTRUCTURED_GRID", 25))
        rc = read_body(in, v);
    fclose(in);
    return rc;
}

/* ---- the same case through the API ----------------------------------------------------------- */

/* The history row of the schema (docs/cli.md), computed here from the API as Python's History
 * does: step, load, P, V, V/V0, max |u|, then per tool travel, fx, fy, fz, |F|, area, active. */
#define MAX_TOOLS 2
#define ROW (6 + 7 * MAX_TOOLS)

static double norm3(const double v[3])
{
    return sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]);
}

static int record(fbf_body *b, int step, int steps, int tools, const int *id, double *start,
                  double *row)
{
    const int n = fbf_body_vertex_count(b);
    double *u = malloc(sizeof *u * 3 * (size_t)n), best = 0;
    int i, t, k;
    if (!row) return free(u), 0;
    if (!u || fbf_body_get_displacements(b, u) != FBF_OK) return free(u), -1;
    for (i = 0; i < n; i++) {
        const double m = sqrt((u[3 * i] * u[3 * i] + u[3 * i + 1] * u[3 * i + 1]) +
                              u[3 * i + 2] * u[3 * i + 2]);
        if (m > best) best = m;
    }
    free(u);
    row += step * ROW;
    row[0] = step, row[1] = (double)step / steps, row[2] = fbf_body_get_pressure(b);
    row[3] = fbf_body_get_volume(b), row[4] = row[3] / fbf_body_get_rest_volume(b);
    row[5] = best;
    for (t = 0; t < tools; t++) {
        double p[3], q[4], d[3], *r = row + 6 + 7 * t;
        fbf_tool_contact c;
        if (fbf_body_get_tool_pose(b, id[t], p, q) != FBF_OK ||
            fbf_body_get_tool_contact(b, id[t], &c) != FBF_OK)
            return -1;
        if (step == 0) memcpy(start + 3 * t, p, sizeof p);
        for (k = 0; k < 3; k++) d[k] = p[k] - start[3 * t + k];
        r[0] = norm3(d), r[1] = c.force[0], r[2] = c.force[1], r[3] = c.force[2];
        r[4] = norm3(c.force), r[5] = c.area, r[6] = c.active_vertices;
    }
    return 0;
}

static fbf_body *create(const fbf_mesh *m)
{
    fbf_body_def def = fbf_default_body_def();
    fbf_body *b = NULL;
    def.vertex_count = m->vertex_count, def.positions = m->positions;
    def.triangle_count = m->triangle_count, def.triangles = m->triangles;
    def.young[0] = def.young[1] = def.young[2] = 30;
    def.surface_tension = 3;
    def.density = 1;
    return fbf_body_create(&def, &b) == FBF_OK ? b : NULL;
}

static fbf_body *fail(fbf_body *b)
{
    fprintf(stderr, "vtk_check: the API run failed: %s\n", fbf_body_last_error(b));
    fbf_body_destroy(b);
    return NULL;
}

static fbf_body *run_hang(const fbf_mesh *m, double *history)
{
    fbf_body *b = create(m);
    int i, s;
    if (!b) return fail(b);
    for (i = 0; i < m->vertex_count; i++)
        if (m->positions[3 * i + 2] > FIX_Z && fbf_body_fix(b, i, FBF_AXIS_ALL) != FBF_OK)
            return fail(b);
    if (record(b, 0, HANG_STEPS, 0, NULL, NULL, history)) return fail(b);
    for (s = 1; s <= HANG_STEPS; s++) {
        const double g[3] = {0, 0, -10}, a[3] = {g[0] * s / HANG_STEPS, g[1] * s / HANG_STEPS,
                                                 g[2] * s / HANG_STEPS};
        if (fbf_body_set_acceleration(b, a) != FBF_OK || fbf_body_step(b, 1) != FBF_OK ||
            record(b, s, HANG_STEPS, 0, NULL, NULL, history))
            return fail(b);
    }
    return b;
}

/* The rotation taking +z to the unit normal, as the command line computes it (cli/tools.c). */
static void rotation_to(const double normal[3], double q[4])
{
    const double len = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    const double n[3] = {normal[0] / len, normal[1] / len, normal[2] / len};
    double w = 1 + n[2], s;
    if (w < 1e-12) {
        q[0] = 1, q[1] = q[2] = q[3] = 0;
        return;
    }
    q[0] = -n[1], q[1] = n[0], q[2] = 0, q[3] = w;
    s = sqrt(q[0] * q[0] + q[1] * q[1] + q[3] * q[3]);
    q[0] /= s, q[1] /= s, q[3] /= s;
}

static fbf_body *run_plates(const fbf_mesh *m, double *history)
{
    double start[3 * MAX_TOOLS];
    const double target[3] = {0, 0, 15}, zero[3] = {0, 0, 0};
    const double normal[2][3] = {{0, 0, 1}, {0, 0, -1}}, move[2][3] = {{0, 0, 0}, {0, 0, -0.3}};
    double lo = m->positions[2], hi = m->positions[2], point[2][3] = {{0, 0, 0}, {0, 0, 0}};
    double best = INFINITY;
    fbf_body *b = create(m);
    int i, k, s, t, nearest = 0, id[2];
    if (!b) return fail(b);
    for (i = 0; i < m->vertex_count; i++) {
        double d = 0;
        for (k = 0; k < 3; k++)
            d += (m->positions[3 * i + k] - target[k]) * (m->positions[3 * i + k] - target[k]);
        if (d < best) best = d, nearest = i;
        lo = fmin(lo, m->positions[3 * i + 2]), hi = fmax(hi, m->positions[3 * i + 2]);
    }
    point[0][2] = lo, point[1][2] = hi + 0.01;
    if (fbf_body_fix(b, nearest, FBF_AXIS_X | FBF_AXIS_Y) != FBF_OK) return fail(b);
    for (t = 0; t < 2; t++) {
        fbf_tool_def def = fbf_default_tool_def();
        def.shape = FBF_TOOL_PLANE;
        def.friction = FBF_FRICTION_NONE;
        def.radius = 0;
        for (k = 0; k < 3; k++) def.half_extents[k] = 0, def.position[k] = point[t][k];
        rotation_to(normal[t], def.rotation);
        if (fbf_body_add_tool(b, &def, id + t) != FBF_OK) return fail(b);
    }
    if (record(b, 0, PLATE_STEPS, 2, id, start, history)) return fail(b);
    for (s = 1; s <= PLATE_STEPS; s++) {
        if (fbf_body_set_acceleration(b, zero) != FBF_OK) return fail(b);
        for (t = 0; t < 2; t++) {
            double p[3], q[4];
            for (k = 0; k < 3; k++) p[k] = point[t][k] + move[t][k] * s / PLATE_STEPS;
            rotation_to(normal[t], q);
            if (fbf_body_set_tool_pose(b, id[t], p, q) != FBF_OK) return fail(b);
        }
        if (fbf_body_step(b, 1) != FBF_OK || record(b, s, PLATE_STEPS, 2, id, start, history))
            return fail(b);
    }
    return b;
}

/* Counts the entries of a and b that differ (as doubles: -0 equals 0). */
static int differ(const char *what, int count, const double *a, const double *b)
{
    int i, bad = 0;
    for (i = 0; i < count; i++)
        if (!(a[i] == b[i])) {
            if (!bad) fprintf(stderr, "vtk_check: %s[%d]: file %.17g, API %.17g\n", what, i,
                              a[i], b[i]);
            bad++;
        }
    if (bad) fprintf(stderr, "vtk_check: %s: %d of %d values differ\n", what, bad, count);
    return bad;
}

static int compare(const vtk *v, fbf_body *b)
{
    const int n = fbf_body_vertex_count(b);
    double *u = malloc(sizeof *u * 12 * (size_t)n), *x = u ? u + 3 * n : NULL;
    double *c = u ? u + 6 * n : NULL, *r = u ? u + 9 * n : NULL, c_max = 0, r_max = 0;
    unsigned *fixed = malloc(sizeof *fixed * (size_t)n);
    int i, bad = 0, fixed_count = 0;
    const double P = fbf_body_pressure(b), V = fbf_body_volume(b);
    const double ratio = V / fbf_body_get_rest_volume(b);
    if (!u || !fixed || v->n != n || fbf_body_get_displacements(b, u) != FBF_OK ||
        fbf_body_get_positions(b, x) != FBF_OK || fbf_body_get_fixed(b, fixed) != FBF_OK ||
        fbf_body_get_contact_forces(b, c) != FBF_OK || fbf_body_get_reactions(b, r) != FBF_OK) {
        fprintf(stderr, "vtk_check: %d vertices in the file, %d in the body\n", v->n, n);
        bad = 1;
    } else {
        bad += differ("displacement", 3 * n, v->displacement, u);
        bad += differ("position", 3 * n, v->points, x);
        bad += differ("contact_force", 3 * n, v->contact, c);
        bad += differ("reaction", 3 * n, v->reaction, r);
        for (i = 0; i < 3 * n; i++)
            c_max = fmax(c_max, fabs(c[i])), r_max = fmax(r_max, fabs(r[i]));
        bad += differ("pressure", 1, &v->pressure, &P);
        bad += differ("volume", 1, &v->volume, &V);
        bad += differ("volume_ratio", 1, &v->volume_ratio, &ratio);
        if (v->cell_data) /* the body's numbers are field data only (issue 23) */
            bad++, fprintf(stderr, "vtk_check: the file has cell data\n");
        for (i = 0; i < n; i++) {
            fixed_count += fixed[i] != 0;
            if ((unsigned)v->fixed[i] != fixed[i] && !bad++)
                fprintf(stderr, "vtk_check: fixed[%d]: file %d, API %u\n", i, v->fixed[i],
                        fixed[i]);
        }
    }
    if (!bad)
        printf("vtk_check: %d vertices (%d fixed), displacements, positions, fixes, contact "
               "forces (largest component %.3g), reactions (%.3g), P = %.17g and V = %.17g "
               "equal to the API's bit for bit\n", n, fixed_count, c_max, r_max, P, V);
    free(u);
    free(fixed);
    return bad != 0;
}

/* The CLI's --csv of the case against the API's rows: every cell == (an empty cell: NaN). */
static int compare_history(const char *path, const double *rows, int steps, int tools)
{
    char line[8192];
    FILE *in = fopen(path, "r");
    int r = 0, bad = 0;
    const int columns = 6 + 7 * tools;
    if (!in || !fgets(line, sizeof line, in)) {
        fprintf(stderr, "vtk_check: cannot read %s\n", path);
        if (in) fclose(in);
        return 1;
    }
    while (fgets(line, sizeof line, in) && r <= steps) {
        const char *p = line;
        int c;
        for (c = 0; c < columns; c++) {
            char *end;
            const double x = *p == ',' || *p == '\n' ? NAN : strtod(p, &end);
            const double want = rows[r * ROW + c];
            if (!(x == want) && !(isnan(x) && isnan(want)) && !bad++)
                fprintf(stderr, "vtk_check: %s row %d column %d: CLI %.17g, API %.17g\n", path,
                        r, c, x, want);
            p = strchr(p, ',');
            if (!p) break;
            p++;
        }
        if (c < columns - 1 && !bad++) fprintf(stderr, "vtk_check: %s row %d short\n", path, r);
        r++;
    }
    fclose(in);
    if (r != steps + 1) return fprintf(stderr, "vtk_check: %s: %d rows\n", path, r), 1;
    if (!bad)
        printf("vtk_check: the %d history rows of %s equal the API's bit for bit\n", r, path);
    return bad != 0;
}

int main(int argc, char **argv)
{
    double history[(HANG_STEPS + 1) * ROW]; /* HANG_STEPS >= PLATE_STEPS */
    char error[FBF_ERROR_SIZE];
    fbf_mesh m;
    fbf_body *b;
    vtk v;
    int rc = 1, plates, steps;
    if (argc < 3 || argc > 5 ||
        (argc >= 4 && strcmp(argv[3], "hang") != 0 && strcmp(argv[3], "plates") != 0)) {
        fprintf(stderr, "usage: vtk_check FILE.vtk MESH.obj [hang|plates [HISTORY.csv]]\n");
        return 2;
    }
    plates = argc >= 4 && !strcmp(argv[3], "plates");
    steps = plates ? PLATE_STEPS : HANG_STEPS;
    if (read_vtk(argv[1], &v) != 0) {
        fprintf(stderr, "vtk_check: cannot read %s as legacy VTK POLYDATA\n", argv[1]);
    } else if (v.steps_field != steps) {
        fprintf(stderr, "vtk_check: %s is of a run of %d steps, not %d\n", argv[1],
                v.steps_field, steps);
    } else if (fbf_mesh_load_obj(argv[2], NULL, &m, error, sizeof error) != FBF_OK) {
        fprintf(stderr, "vtk_check: %s: %s\n", argv[2], error);
    } else {
        if ((b = plates ? run_plates(&m, history) : run_hang(&m, history))) rc = compare(&v, b);
        if (b && argc == 5 && compare_history(argv[4], history, steps, plates ? 2 : 0)) rc = 1;
        fbf_body_destroy(b);
        fbf_mesh_free(&m);
    }
    free(v.points), free(v.displacement), free(v.contact), free(v.reaction), free(v.fixed);
    return rc;
}
