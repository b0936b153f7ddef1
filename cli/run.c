/* `fiberfluid run`: the mesh, the body, the loads in steps, the files. */
#define _POSIX_C_SOURCE 200809L /* isatty, mkdir, clock_gettime */
#include "cli.h"
#include "run_state.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* ---- failures and files ---------------------------------------------------------------------- */

/* A failure after the run's first one (a .pvd or the --csv written after it): noted in s->also,
 * printed after the first, which keeps its status, message and exit code. */
static int also_failed(run_state *s, const char *what, fbf_status st, const char *message)
{
    const size_t used = strlen(s->also);
    char shown[200], entry[CLI_MESSAGE];
    size_t n;
    cli_abbreviate(shown, sizeof shown, what);
    snprintf(entry, sizeof entry, "%s%s: %s%s%.200s", used ? "; " : "", shown,
             fbf_status_string(st), message && message[0] ? ": " : "", message ? message : "");
    n = strlen(entry);
    if (used + n < sizeof s->also) memcpy(s->also + used, entry, n + 1); /* else: the first ones */
    return s->exit_code;
}

int run_refused(run_state *s, const char *what, fbf_status st, const char *message)
{
    if (s->exit_code) return also_failed(s, what, st, message);
    cli_abbreviate(s->what, sizeof s->what, what);
    snprintf(s->message, sizeof s->message, "%s", message ? message : "");
    s->status = st;
    return s->exit_code = CLI_REFUSED;
}

static int usage(run_state *s, const char *what)
{
    if (s->exit_code) return also_failed(s, what, FBF_E_INVALID_ARGUMENT, NULL);
    cli_abbreviate(s->what, sizeof s->what, what);
    s->message[0] = '\0';
    s->status = FBF_E_INVALID_ARGUMENT;
    return s->exit_code = CLI_USAGE;
}

int run_write_failed(run_state *s, const char *path)
{
    char message[FBF_ERROR_SIZE];
    snprintf(message, sizeof message, "cannot write the file%s%s", errno ? ": " : "",
             errno ? strerror(errno) : "");
    return run_refused(s, path, FBF_E_IO, message);
}

int run_path(run_state *s, char *path, const char *format, ...)
{
    char message[FBF_ERROR_SIZE];
    va_list ap;
    int n;
    va_start(ap, format);
    n = vsnprintf(path, CLI_PATH, format, ap);
    va_end(ap);
    if (n >= 0 && n < CLI_PATH) return 0;
    snprintf(message, sizeof message, "the path is too long (%d bytes; at most %d)", n,
             CLI_PATH - 1);
    return run_refused(s, path, FBF_E_IO, message);
}

static int body_refused(run_state *s, const char *what, fbf_status st)
{
    return run_refused(s, what, st, fbf_body_get_last_error(s->body));
}

void run_wrote(const char *path, void *user)
{
    run_state *s = user;
    const size_t len = strlen(path) + 1;
    char *copy;
    if (s->file_count == s->file_capacity) {
        const int cap = s->file_capacity ? 2 * s->file_capacity : 64;
        char **grown = realloc(s->files, (size_t)cap * sizeof *grown);
        if (!grown) {
            s->files_unlisted++;
            return;
        }
        s->files = grown, s->file_capacity = cap;
    }
    if (!(copy = malloc(len))) {
        s->files_unlisted++;
        return;
    }
    memcpy(copy, path, len);
    s->files[s->file_count++] = copy;
}

/* Makes dir and the folders above it; -1 with errno set. */
static int make_folders(const char *dir)
{
    const size_t len = strlen(dir);
    char *path = malloc(len + 1);
    size_t k;
    int rc = 0, error;
    if (!path) return -1;
    memcpy(path, dir, len + 1);
    for (k = 1; k <= len && !rc; k++)
        if (path[k] == '/' || path[k] == '\0') {
            const char c = path[k];
            path[k] = '\0';
            if (mkdir(path, 0777) != 0 && errno != EEXIST) rc = -1;
            path[k] = c;
        }
    error = errno; /* mkdir's, kept past free */
    free(path);
    errno = rc ? error : 0;
    return rc;
}

/* The folders of the --csv file's path. */
static int csv_folder(const char *path)
{
    const char *slash = strrchr(path, '/');
    char *dir;
    int rc;
    if (!slash || slash == path) return 0;
    if (!(dir = malloc((size_t)(slash - path) + 1))) return -1;
    memcpy(dir, path, (size_t)(slash - path));
    dir[slash - path] = '\0';
    rc = make_folders(dir);
    free(dir);
    return rc;
}

/* The files' base name: --name, else the mesh's file name without its extension. Its whole
 * length is kept in name_length (check_names refuses one that does not fit). */
static void mesh_name(run_state *s)
{
    const char *base = strrchr(s->o->mesh, '/'), *dot;
    size_t len;
    base = base ? base + 1 : s->o->mesh;
    if (s->o->name) base = s->o->name;
    dot = strrchr(base, '.');
    len = dot && !s->o->name && dot != base ? (size_t)(dot - base) : strlen(base);
    s->name_length = len;
    if (len >= sizeof s->name) len = 0;
    memcpy(s->name, base, len);
    s->name[len] = '\0';
}

/* The longest file name the run would write: NAME_tool<T>_<steps>.vtp (T the last tool), or
 * NAME_<steps>.vtp without tools, or NAME_pressure.svg when that is longer. */
static size_t longest_file_name(const run_state *s)
{
    const cli_run_options *o = s->o;
    const int frame = o->tool_count
                          ? snprintf(NULL, 0, "_tool%d_%03d.vtp", o->tool_count - 1, o->steps)
                          : snprintf(NULL, 0, "_%03d.vtp", o->steps);
    const size_t plots = strlen("_pressure.svg");
    return s->name_length + (frame > 0 && (size_t)frame > plots ? (size_t)frame : plots);
}

/* Before anything runs: the name goes into the VTK XML and SVG files (UTF-8 text, no control
 * character), every file's name fits in CLI_NAME_MAX bytes and its path in CLI_PATH - 1. A
 * usage error names the part that is wrong; nothing is cut. */
static int check_names(run_state *s)
{
    const char *from = s->o->name ? "--name" : "the mesh's file name (give --name)";
    const size_t longest = longest_file_name(s), out = strlen(s->o->out_dir);
    char what[CLI_MESSAGE], shown[160];
    cli_abbreviate(shown, sizeof shown, s->o->name ? s->o->name : s->o->mesh);
    if (s->name_length >= sizeof s->name || longest > CLI_NAME_MAX) {
        snprintf(what, sizeof what, "%s '%s': the name is too long (%lu bytes): its files' names "
                 "would be %lu bytes, more than %d", from, shown, (unsigned long)s->name_length,
                 (unsigned long)longest, CLI_NAME_MAX);
        return usage(s, what);
    }
    if (!cli_xml_text_ok(s->name)) {
        snprintf(what, sizeof what, "%s '%s': the name has a control character or is not "
                 "UTF-8 (the VTK XML and SVG files cannot hold it)", from, shown);
        return usage(s, what);
    }
    if (out + 1 + longest >= CLI_PATH) {
        cli_abbreviate(shown, sizeof shown, s->o->out_dir);
        snprintf(what, sizeof what, "--out '%s' (%lu bytes): the files' paths would be %lu bytes, "
                 "more than %d", shown, (unsigned long)out, (unsigned long)(out + 1 + longest),
                 CLI_PATH - 1);
        return usage(s, what);
    }
    return 0;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ---- set-up ---------------------------------------------------------------------------------- */

static int allocate(run_state *s)
{
    const size_t n = (size_t)s->n, steps = (size_t)s->o->steps + 1;
    double **v[] = {&s->disp, &s->contact, &s->reaction, &s->target, &s->applied, &s->xyz};
    size_t k;
    for (k = 0; k < sizeof v / sizeof *v; k++)
        if (!(*v[k] = calloc(3 * n, sizeof **v[k]))) return -1;
    s->pressure = calloc(steps, sizeof *s->pressure);
    s->volume_error = calloc(steps, sizeof *s->volume_error);
    s->tool_force = calloc(steps * (size_t)(s->o->tool_count + 1), sizeof *s->tool_force);
    s->fixed = calloc(n, sizeof *s->fixed);
    s->history = calloc(steps * (size_t)history_width(s), sizeof *s->history);
    s->tool_start = calloc(3 * (size_t)(s->o->tool_count + 1), sizeof *s->tool_start);
    s->magnitude = calloc(n, sizeof *s->magnitude);
    s->tool_xyz = calloc(3 * CLI_TOOL_MAX_VERTICES, sizeof *s->tool_xyz);
    s->tool_triangles = calloc(3 * CLI_TOOL_MAX_TRIANGLES, sizeof *s->tool_triangles);
    s->force_vertices = calloc(n, sizeof *s->force_vertices);
    return s->pressure && s->volume_error && s->tool_force && s->fixed && s->force_vertices &&
                   s->history && s->tool_start && s->magnitude && s->tool_xyz && s->tool_triangles
               ? 0 : -1;
}

static int progress(int done, int total, void *user)
{
    const run_state *s = user;
    fprintf(stderr, "\rstep %d/%d  increment %d/%d   ", s->step, s->o->steps, done, total);
    fflush(stderr);
    return 0;
}

/* 1 for a regular file that opens: a load that fails on it failed on its content. */
static int readable(const char *path)
{
    struct stat st;
    FILE *f;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode) || !(f = fopen(path, "r"))) return 0;
    fclose(f);
    return 1;
}

/* What to try when the mesh is refused: check it and repair it, with its name (the paths
 * shell-quoted, to paste as they are). NULL without memory. */
static const char *repair_hint(run_state *s)
{
    static const char format[] = "the mesh has problems: see them with `fiberfluid check %s` "
                                 "and try `fiberfluid repair %s %s`, then run on the repaired file";
    char *repaired = malloc(s->name_length + sizeof "-repaired.obj");
    char *mesh = cli_shell_word(s->o->mesh), *out = NULL;
    int n;
    if (repaired) {
        memcpy(repaired, s->name, s->name_length);
        memcpy(repaired + s->name_length, "-repaired.obj", sizeof "-repaired.obj");
        out = cli_shell_word(repaired);
    }
    free(s->hint_text), s->hint_text = NULL;
    if (mesh && out && (n = snprintf(NULL, 0, format, mesh, mesh, out)) > 0 &&
        (s->hint_text = malloc((size_t)n + 1)))
        snprintf(s->hint_text, (size_t)n + 1, format, mesh, mesh, out);
    free(repaired), free(mesh), free(out);
    return s->hint_text;
}

static int load(run_state *s)
{
    char error[FBF_ERROR_SIZE];
    fbf_status st = fbf_mesh_load_obj(s->o->mesh, NULL, &s->mesh, error, sizeof error);
    char what[CLI_MESSAGE], shown[CLI_MESSAGE - 16];
    if (st != FBF_OK) {
        cli_abbreviate(shown, sizeof shown, s->o->mesh);
        snprintf(what, sizeof what, "cannot load %s", shown);
        if (readable(s->o->mesh)) s->hint = repair_hint(s);
        return run_refused(s, what, st, error);
    }
    s->n = s->mesh.vertex_count, s->nt = s->mesh.triangle_count;
    return allocate(s) ? run_refused(s, "out of memory", FBF_E_NOMEM, NULL) : 0;
}

static int create(run_state *s)
{
    fbf_body_def def = s->o->def;
    char error[FBF_ERROR_SIZE];
    fbf_status st;
    def.vertex_count = s->n, def.positions = s->mesh.positions;
    def.triangle_count = s->nt, def.triangles = s->mesh.triangles;
    if (s->tty) def.progress = progress, def.progress_user = s;
    st = fbf_body_create_ex(&def, &s->body, error, sizeof error);
    if (st == FBF_E_BAD_MESH) s->hint = repair_hint(s);
    return st != FBF_OK ? run_refused(s, "the body was refused", st, error) : 0;
}

/* Marks the selection's vertices; a selection that takes none is a usage error. */
static int select_vertices(run_state *s, const cli_selection *sel, const char *option,
                           unsigned char *mark)
{
    char error[CLI_MESSAGE], what[CLI_MESSAGE + 64];
    int count = cli_selection_apply(sel, s->n, s->mesh.positions, s->o->up_axis, mark, error);
    if (count < 0) {
        snprintf(what, sizeof what, "%s '%s': %s", option, sel->spec, error);
        return usage(s, what);
    }
    if (count == 0) {
        snprintf(what, sizeof what, "%s '%s' selects no vertex", option, sel->spec);
        return usage(s, what);
    }
    return 0;
}

static int fix(run_state *s)
{
    unsigned char *mark = malloc((size_t)s->n);
    int f, i, rc = 0;
    fbf_status st;
    if (!mark) return run_refused(s, "out of memory", FBF_E_NOMEM, NULL);
    for (f = 0; f < s->o->fix_count && !rc; f++) {
        memset(mark, 0, (size_t)s->n);
        rc = select_vertices(s, s->o->fixes + f, "--fix", mark);
        for (i = 0; i < s->n && !rc; i++)
            if (mark[i]) s->fixed[i] |= s->o->fixes[f].axes;
    }
    for (i = 0; i < s->n && !rc; i++)
        if (s->fixed[i] && (st = fbf_body_fix(s->body, i, s->fixed[i])) != FBF_OK)
            rc = body_refused(s, "fix", st);
    for (i = 0; i < s->n; i++) s->fixed_count += s->fixed[i] != 0;
    free(mark);
    return rc;
}

/* The target force of every vertex: the sum of the --force entries that select it. */
static int forces(run_state *s)
{
    unsigned char *mark = calloc((size_t)s->n, 1), *any = calloc((size_t)s->n, 1);
    int f, i, k, rc = 0;
    if (!mark || !any) rc = run_refused(s, "out of memory", FBF_E_NOMEM, NULL);
    for (f = 0; f < s->o->force_count && !rc; f++) {
        memset(mark, 0, (size_t)s->n);
        rc = select_vertices(s, &s->o->forces[f].where, "--force", mark);
        for (i = 0; i < s->n && !rc; i++)
            for (k = 0; k < 3 && mark[i]; k++)
                s->target[3 * i + k] += s->o->forces[f].f[k], any[i] = 1;
    }
    for (i = 0; i < s->n && !rc; i++)
        if (any[i]) s->force_vertices[s->force_count++] = i;
    free(mark);
    free(any);
    return rc;
}

/* Adds the tools at their first poses; the min/max anchors are resolved here, on the rest
 * mesh (o is s->o, writable). */
static int tools(run_state *s, cli_run_options *o)
{
    int t;
    for (t = 0; t < o->tool_count; t++) {
        fbf_tool_def def;
        fbf_status st;
        cli_tool_resolve(o->tools + t, s->n, s->mesh.positions);
        def = cli_tool_def(o->tools + t);
        if ((st = fbf_body_add_tool(s->body, &def, s->tool_ids + t)) != FBF_OK)
            return body_refused(s, "tool", st);
    }
    return 0;
}

/* Grabs the patches, where the body is at the start (the rest shape). */
static int grabs(run_state *s)
{
    int g;
    for (g = 0; g < s->o->grab_count; g++) {
        const cli_grab *grab = s->o->grabs + g;
        fbf_status st = fbf_body_grab_ex(s->body, grab->point, grab->radius, grab->falloff,
                                         s->grab_ids + g);
        if (st != FBF_OK) return body_refused(s, "grab", st);
    }
    return 0;
}

/* ---- the steps ------------------------------------------------------------------------------- */

/* Step s's targets: s/steps of each load, computed as value * s / steps. */
static int targets(run_state *s, int step)
{
    const int steps = s->o->steps;
    double a[3], *f = s->applied;
    fbf_status st;
    int i, k, t;
    for (k = 0; k < 3; k++) a[k] = s->o->gravity[k] * step / steps;
    if ((st = fbf_body_set_acceleration(s->body, a)) != FBF_OK)
        return body_refused(s, "gravity", st);
    for (i = 0; i < 3 * s->n; i++) f[i] = s->target[i] * step / steps;
    for (i = 0; i < s->force_count; i++) { /* packed in place for set_forces, then unpacked */
        const int v = s->force_vertices[i];
        for (k = 0; k < 3; k++) s->xyz[3 * i + k] = f[3 * v + k];
    }
    if (s->force_count &&
        (st = fbf_body_set_forces(s->body, s->force_count, s->force_vertices, s->xyz)) != FBF_OK)
        return body_refused(s, "force", st);
    for (t = 0; t < s->o->tool_count; t++) {
        double p[3], q[4];
        cli_tool_pose(s->o->tools + t, step, steps, p, q);
        if ((st = fbf_body_set_tool_pose(s->body, s->tool_ids[t], p, q)) != FBF_OK)
            return body_refused(s, "tool pose", st);
    }
    for (t = 0; t < s->o->grab_count; t++) {
        double d[3];
        cli_grab_displacement(s->o->grabs + t, step, steps, d);
        if ((st = fbf_body_move_grab(s->body, s->grab_ids[t], d)) != FBF_OK)
            return body_refused(s, "grab move", st);
    }
    return 0;
}

static double push(const cli_tool *t, const fbf_tool_contact *c)
{
    const double *n = t->normal, len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (t->shape == FBF_TOOL_PLANE) /* the body pushes the plane into its solid: along -n */
        return -(c->force[0] * n[0] + c->force[1] * n[1] + c->force[2] * n[2]) / len;
    return sqrt(c->force[0] * c->force[0] + c->force[1] * c->force[1] + c->force[2] * c->force[2]);
}

static int measure(run_state *s, int step)
{
    fbf_tool_contact c;
    int t;
    s->pressure[step] = fbf_body_get_pressure(s->body);
    s->volume_error[step] = fbf_body_get_volume(s->body) / fbf_body_get_rest_volume(s->body) - 1;
    for (t = 0; t < s->o->tool_count; t++) {
        if (fbf_body_get_tool_contact(s->body, s->tool_ids[t], &c) != FBF_OK)
            return body_refused(s, "tool contact", FBF_E_INVALID_ARGUMENT);
        s->tool_force[step * s->o->tool_count + t] = push(s->o->tools + t, &c);
    }
    if (fbf_body_get_displacements(s->body, s->disp) != FBF_OK ||
        fbf_body_get_contact_forces(s->body, s->contact) != FBF_OK ||
        fbf_body_get_reactions(s->body, s->reaction) != FBF_OK ||
        fbf_body_get_positions(s->body, s->xyz) != FBF_OK ||
        fbf_body_get_fixed(s->body, s->fixed) != FBF_OK || history_record(s, step))
        return body_refused(s, "read-out", FBF_E_INVALID_ARGUMENT);
    return 0;
}

double run_max_displacement(const run_state *s, int *vertex)
{
    double best = 0;
    int i;
    *vertex = 0;
    for (i = 0; i < s->n; i++) {
        const double *u = s->disp + 3 * i, m = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        if (m > best) best = m, *vertex = i;
    }
    return best;
}

static void tally(run_state *s, double seconds)
{
    fbf_step_stats stats;
    fbf_timings t;
    s->seconds += seconds;
    if (fbf_body_get_stats(s->body, &stats) == FBF_OK) {
        s->increments += stats.increments, s->rejected += stats.rejected;
        s->blocked = stats.tool_blocked_vertices;
        if (stats.tool_blocked_depth > s->blocked_depth) s->blocked_depth = stats.tool_blocked_depth;
    }
    if (fbf_body_get_timings(s->body, &t) == FBF_OK)
        s->timings.assembly += t.assembly, s->timings.factor += t.factor,
        s->timings.solve += t.solve;
}

static void report_step(const run_state *s, int step, double seconds)
{
    int v;
    const double m = run_max_displacement(s, &v);
    fprintf(stderr, "\rstep %d/%d: P = %.6g, V/V0 - 1 = %.2e, max |u| = %.6g (vertex %d), "
                    "%.2f s\n", step, s->o->steps, s->pressure[step], s->volume_error[step], m, v,
            seconds);
    if (s->blocked) /* fixed vertices a tool cannot push: their supports hold them inside it */
        fprintf(stderr, "  %d fixed vertices held inside a tool (deepest %.3g)\n", s->blocked,
                s->blocked_depth);
}

/* ---- files ----------------------------------------------------------------------------------- */

static int write_frame(run_state *s, int step)
{
    char path[CLI_PATH];
    fbf_mesh m;
    fbf_status st;
    if (s->o->write_obj) {
        if (run_path(s, path, "%s/%s_%03d.obj", s->o->out_dir, s->name, step)) return s->exit_code;
        if ((st = fbf_body_to_mesh(s->body, NULL, &m)) != FBF_OK)
            return body_refused(s, "mesh", st);
        st = fbf_mesh_save_obj(path, &m);
        fbf_mesh_free(&m);
        if (st != FBF_OK) return run_refused(s, path, st, "cannot write the file");
        run_wrote(path, s);
    }
    return s->o->write_vtk ? run_write_vtk_files(s, step) : 0;
}

static int due(const run_state *s, int step)
{
    return step == s->o->steps || (s->o->every > 0 && step % s->o->every == 0);
}

static int pictures(run_state *s)
{
    char path[CLI_PATH], title[512]; /* the title fits: the name is at most CLI_NAME_MAX */
    cli_picture p;
    cli_history h;
    memset(&p, 0, sizeof p);
    if (run_path(s, path, "%s/%s.svg", s->o->out_dir, s->name)) return s->exit_code;
    snprintf(title, sizeof title, "fiberfluid %s: %s, %d vert%s fixed, %d tool%s, %d load step%s",
             fbf_version_string(), s->name, s->fixed_count, s->fixed_count == 1 ? "ex" : "ices",
             s->o->tool_count, s->o->tool_count == 1 ? "" : "s", s->o->steps,
             s->o->steps == 1 ? "" : "s");
    p.path = path, p.title = title, p.o = s->o;
    p.vertex_count = s->n, p.triangle_count = s->nt, p.rest = s->mesh.positions;
    p.deformed = s->xyz, p.triangles = s->mesh.triangles, p.fixed = s->fixed;
    p.applied = s->force_count ? s->applied : NULL;
    p.contact = s->o->tool_count ? s->contact : NULL;
    p.pressure = s->pressure[s->o->steps], p.volume_ratio = 1 + s->volume_error[s->o->steps];
    errno = 0;
    if (cli_write_picture(&p)) return run_write_failed(s, path);
    run_wrote(path, s);
    h.steps = s->o->steps, h.tool_count = s->o->tool_count, h.pressure = s->pressure;
    h.volume_error = s->volume_error, h.tool_force = s->tool_force;
    if (run_path(s, path, "%s/%s", s->o->out_dir, s->name)) return s->exit_code;
    errno = 0;
    if (cli_write_plots(path, s->o, &h, run_wrote, s))
        return run_refused(s, path, FBF_E_IO, errno ? strerror(errno) : "cannot write the plots");
    return 0;
}

/* ---- the run --------------------------------------------------------------------------------- */

static int steps(run_state *s)
{
    fbf_status st;
    int step;
    if (measure(s, 0) || (s->o->every > 0 && write_frame(s, 0))) return s->exit_code;
    for (step = 1; step <= s->o->steps; step++) {
        const double t0 = now();
        s->step = step;
        if (targets(s, step)) return s->exit_code;
        if ((st = fbf_body_step(s->body, s->o->increments)) != FBF_OK) {
            char what[64];
            if (s->tty) fputc('\n', stderr);
            snprintf(what, sizeof what, "step %d of %d", step, s->o->steps);
            if (st == FBF_E_DIVERGED)
                s->hint = "try more --increments, an adaptive --tolerance (e.g. 1e-3), "
                          "--mode nonlinear, a stiffer --young or a larger --surface-tension, "
                          "or more --steps";
            return body_refused(s, what, st);
        }
        tally(s, now() - t0);
        if (measure(s, step)) return s->exit_code;
        if (s->tty) report_step(s, step, now() - t0);
        if (due(s, step) && write_frame(s, step)) return s->exit_code;
    }
    return s->o->write_svg ? pictures(s) : 0;
}

static void summary_text(const run_state *s)
{
    int v;
    const double m = run_max_displacement(s, &v);
    printf("%s: %d vertices, %d fixed, %d steps (%d increments): P = %.6g, V/V0 = %.12f, "
           "max |u| = %.6g at vertex %d, %.2f s; %d files in %s\n", s->name, s->n,
           s->fixed_count, s->step, s->increments, s->pressure[s->step],
           1 + s->volume_error[s->step], m, v, s->seconds, s->file_count, s->o->out_dir);
}

/* The .pvd files and the --csv, also after a failure (the frames and the rows done); a failure
 * here after an earlier one goes into s->also. A file is listed only once written. */
static void write_collections(run_state *s)
{
    const char *csv = s->o->csv;
    if (s->pvd_count) (void)run_write_pvds(s);
    if (!csv || !s->history) return;
    errno = 0;
    if (csv_folder(csv) || history_csv(s, csv)) (void)run_write_failed(s, csv);
    else run_wrote(csv, s);
}

static void print_failure(const run_state *s)
{
    if (s->exit_code == CLI_USAGE) fprintf(stderr, "fiberfluid run: %s\n", s->what);
    else fprintf(stderr, "fiberfluid run: %s: %s%s%s\n", s->what, fbf_status_string(s->status),
                 s->message[0] ? ": " : "", s->message);
    if (s->hint) fprintf(stderr, "fiberfluid run: hint: %s\n", s->hint);
    if (s->also[0]) fprintf(stderr, "fiberfluid run: also: %s\n", s->also);
    if (s->exit_code == CLI_USAGE) fprintf(stderr, "see fiberfluid run --help\n");
}

int cli_run(cli_run_options *o)
{
    run_state s;
    int rc, i;
    memset(&s, 0, sizeof s);
    s.o = o;
    s.tty = !o->quiet && isatty(STDERR_FILENO);
    mesh_name(&s);
    rc = check_names(&s);
    if (!rc) rc = load(&s);
    if (!rc && make_folders(o->out_dir)) {
        char message[FBF_ERROR_SIZE];
        snprintf(message, sizeof message, "cannot make it: %s", strerror(errno));
        rc = run_refused(&s, o->out_dir, FBF_E_IO, message);
    }
    if (!rc) rc = create(&s);
    if (!rc) rc = fix(&s);
    if (!rc) rc = forces(&s);
    if (!rc) rc = tools(&s, o);
    if (!rc) rc = grabs(&s);
    if (!rc) rc = steps(&s);
    write_collections(&s);
    rc = s.exit_code; /* the first failure's */
    if (rc) print_failure(&s);
    if (o->json) run_summary_json(&s);
    else if (!rc && !o->quiet) summary_text(&s);
    fbf_body_destroy(s.body);
    fbf_mesh_free(&s.mesh);
    free(s.disp), free(s.contact), free(s.reaction), free(s.target), free(s.applied);
    free(s.xyz), free(s.pressure), free(s.volume_error), free(s.tool_force), free(s.fixed);
    free(s.force_vertices), free(s.history), free(s.tool_start), free(s.pvd);
    free(s.magnitude), free(s.tool_xyz), free(s.tool_triangles), free(s.hint_text);
    for (i = 0; i < s.file_count; i++) free(s.files[i]);
    free(s.files);
    return rc;
}
