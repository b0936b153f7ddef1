/* `fiberfluid run`'s VTK frames: the body and each tool per written step in every --format, and
 * the .pvd collections (the writers are in vtk.c, the tools' surfaces in tool_mesh.c). */
#include "cli.h"
#include "run_state.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const format_ext[3] = {"vtp", "vtu", "vtk"};

static void field(cli_surface *f, const char *name, double value, int integer)
{
    cli_field_value *v = f->fields + f->field_count++;
    v->name = name, v->components = 1, v->integer = integer, v->value[0] = value;
}

static void array(cli_surface *f, const char *name, int components, const double *values,
                  const unsigned *flags)
{
    cli_point_array *a = f->arrays + f->array_count++;
    a->name = name, a->components = components, a->values = values, a->flags = flags;
}

/* The body at step `step`: point arrays per vertex, the numbers of the body as field data. */
static void body_surface(run_state *s, int step, cli_surface *f)
{
    const double *row = s->history + (size_t)step * history_width(s);
    int i;
    for (i = 0; i < s->n; i++) { /* as max_u in the history */
        const double *u = s->disp + 3 * i;
        s->magnitude[i] = sqrt((u[0] * u[0] + u[1] * u[1]) + u[2] * u[2]);
    }
    memset(f, 0, sizeof *f);
    f->vertex_count = s->n, f->triangle_count = s->nt;
    f->positions = s->xyz, f->triangles = s->mesh.triangles;
    array(f, "displacement", 3, s->disp, NULL);
    array(f, "displacement_magnitude", 1, s->magnitude, NULL);
    array(f, "contact_force", 3, s->contact, NULL);
    array(f, "reaction", 3, s->reaction, NULL);
    array(f, "applied_force", 3, s->applied, NULL);
    array(f, "fixed", 1, NULL, s->fixed);
    field(f, "pressure", row[1], 0);
    field(f, "volume", row[2], 0);
    field(f, "rest_volume", fbf_body_get_rest_volume(s->body), 0);
    field(f, "volume_ratio", row[3], 0);
    field(f, "load", row[0], 0);
    field(f, "time", history_time(s, step), 0);
    field(f, "step", step, 1);
    field(f, "steps", s->o->steps, 1);
}

/* Tool t at step `step` (its surface in s->tool_xyz), its force, area and travel as field data. */
static void tool_surface(run_state *s, int step, int t, const double centre[3], double diagonal,
                         cli_surface *f)
{
    const double *row = s->history + (size_t)step * history_width(s) + HISTORY_COLUMNS +
                        HISTORY_TOOL_COLUMNS * t;
    double p[3], q[4];
    cli_field_value *force;
    memset(f, 0, sizeof *f);
    (void)fbf_body_get_tool_pose(s->body, s->tool_ids[t], p, q);
    f->vertex_count = cli_tool_surface(s->o->tools + t, p, q, centre, diagonal, s->tool_xyz,
                                       s->tool_triangles, &f->triangle_count);
    f->positions = s->tool_xyz, f->triangles = s->tool_triangles;
    field(f, "tool", t, 1);
    force = f->fields + f->field_count;
    field(f, "force", row[1], 0);
    force->components = 3, force->value[1] = row[2], force->value[2] = row[3];
    field(f, "force_magnitude", row[4], 0);
    field(f, "area", row[5], 0);
    field(f, "active_vertices", row[6], 1);
    field(f, "travel", row[0], 0);
    field(f, "load", row[-HISTORY_TOOL_COLUMNS * t - HISTORY_COLUMNS], 0);
    field(f, "time", history_time(s, step), 0);
    field(f, "step", step, 1);
}

/* The centre and diagonal of the body's bounding box now (a plane's patch is sized to it). */
static double bounds(const run_state *s, double centre[3])
{
    double lo[3], hi[3];
    int i, k;
    for (k = 0; k < 3; k++) lo[k] = hi[k] = s->xyz[k];
    for (i = 0; i < s->n; i++)
        for (k = 0; k < 3; k++)
            lo[k] = fmin(lo[k], s->xyz[3 * i + k]), hi[k] = fmax(hi[k], s->xyz[3 * i + k]);
    for (k = 0; k < 3; k++) centre[k] = (lo[k] + hi[k]) / 2;
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

static int remember(run_state *s, double time, int part, const char *base)
{
    if (s->pvd_count == s->pvd_capacity) {
        const int cap = s->pvd_capacity ? 2 * s->pvd_capacity : 64;
        cli_pvd_entry *grown = realloc(s->pvd, (size_t)cap * sizeof *grown);
        if (!grown) return -1;
        s->pvd = grown, s->pvd_capacity = cap;
    }
    s->pvd[s->pvd_count].time = time, s->pvd[s->pvd_count].part = part;
    memcpy(s->pvd[s->pvd_count].file, base, strlen(base) + 1);
    s->pvd_count++;
    return 0;
}

/* base = the printf of format, whole (a file name: cli_run checked that the longest fits). */
static int base_name(run_state *s, char *base, size_t size, const char *format, int a, int b)
{
    const int n = snprintf(base, size, format, s->name, a, b);
    return n >= 0 && (size_t)n < size ? 0
                                      : run_refused(s, base, FBF_E_IO, "the file name is too long");
}

/* The body's and each tool's file of frame `step` in every --format. */
int run_write_vtk_files(run_state *s, int step)
{
    char path[CLI_PATH], base[sizeof s->pvd->file], title[400]; /* the title: under 400 bytes,
                                                                   as the name is at most 255 */
    cli_surface f;
    double centre[3], diagonal = bounds(s, centre);
    int part, k;
    for (part = 0; part <= s->o->tool_count; part++) {
        if (part == 0) {
            if (base_name(s, base, sizeof base, "%s_%03d", step, 0)) return s->exit_code;
            body_surface(s, step, &f);
            snprintf(title, sizeof title, "fiberfluid %s: %s, step %d of %d",
                     fbf_version_string(), s->name, step, s->o->steps);
        } else {
            if (base_name(s, base, sizeof base, "%s_tool%d_%03d", part - 1, step))
                return s->exit_code;
            tool_surface(s, step, part - 1, centre, diagonal, &f);
            snprintf(title, sizeof title, "fiberfluid %s: %s, tool %d (%s), step %d of %d",
                     fbf_version_string(), s->name, part - 1,
                     cli_tool_shape_name(s->o->tools[part - 1].shape), step, s->o->steps);
        }
        f.title = title;
        for (k = 0; k < 3; k++) {
            if (!(s->o->formats & (1 << k))) continue;
            if (run_path(s, path, "%s/%s.%s", s->o->out_dir, base, format_ext[k]))
                return s->exit_code;
            if (cli_write_surface(path, 1 << k, &f)) return run_write_failed(s, path);
            run_wrote(path, s);
        }
        if (remember(s, history_time(s, step), part, base))
            return run_refused(s, "out of memory", FBF_E_NOMEM, NULL);
    }
    return 0;
}

/* NAME.pvd (the .vtp files, else the .vtu), NAME_vtu.pvd when both are written. */
int run_write_pvds(run_state *s)
{
    char path[CLI_PATH], comment[600]; /* the comment fits: the name is at most 255 bytes */
    int k, first = 1;
    const char *time = "the load fraction step/steps";
    for (k = 0; k < s->o->tool_count; k++) {
        const double *m = s->o->tools[k].move;
        if (m[0] != 0 || m[1] != 0 || m[2] != 0) {
            time = "the travel of the first moving tool, |p(step) - p(0)|";
            break;
        }
    }
    snprintf(comment, sizeof comment, "fiberfluid %s: %s; timestep: %s; part 0 the body, "
             "part 1 + t tool t", fbf_version_string(), s->name, time);
    for (k = 0; k < 2 && s->pvd_count; k++) {
        if (!(s->o->formats & (1 << k))) continue;
        if (run_path(s, path, "%s/%s%s.pvd", s->o->out_dir, s->name, first ? "" : "_vtu"))
            return s->exit_code;
        if (cli_write_pvd(path, format_ext[k], comment, s->pvd_count, s->pvd))
            return run_write_failed(s, path);
        run_wrote(path, s);
        first = 0;
    }
    return 0;
}
