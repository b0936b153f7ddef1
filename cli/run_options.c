/* `fiberfluid run`: the options, one handler each (cli_usage lists them). */
#include "cli.h"

#include <stdio.h>
#include <string.h>

typedef int (*handler)(cli_run_options *o, const char *value, char *error);

typedef struct option {
    const char *name;
    int takes_value;
    handler set;
} option;

static int bad_value(const char *name, const char *value, const char *want, char *error)
{
    snprintf(error, CLI_MESSAGE, "--%s: '%s' %s", name, value, want);
    return -1;
}

/* The options that store their value (or a flag) as given. */
#define STORE(fn, field)                                                                          \
    static int fn(cli_run_options *o, const char *v, char *e)                                     \
    {                                                                                             \
        (void)e;                                                                                  \
        o->field = v;                                                                             \
        return 0;                                                                                 \
    }
#define FLAG(fn, field, value)                                                                    \
    static int fn(cli_run_options *o, const char *v, char *e)                                     \
    {                                                                                             \
        (void)v, (void)e;                                                                         \
        o->field = value;                                                                         \
        return 0;                                                                                 \
    }
STORE(opt_mesh, mesh)
/* --out: a folder; "" would write into the root (the files' paths start with "/"). */
static int opt_out(cli_run_options *o, const char *v, char *e)
{
    if (!v[0]) return snprintf(e, CLI_MESSAGE, "--out needs a folder (\"\" is none)"), -1;
    o->out_dir = v;
    return 0;
}

/* --name: the files' base name, inside --out: no path separator, not "." or "..". */
static int opt_name(cli_run_options *o, const char *v, char *e)
{
    if (!v[0] || strchr(v, '/') || strchr(v, '\\') || !strcmp(v, ".") || !strcmp(v, ".."))
        return snprintf(e, CLI_MESSAGE, "--name '%s': a file name without '/', '\\', '.' or "
                        "'..' (the files go into --out)", v), -1;
    o->name = v;
    return 0;
}
STORE(opt_units, length_unit)
STORE(opt_force_unit, force_unit)
STORE(opt_pressure_unit, pressure_unit)
FLAG(opt_quiet, quiet, 1)
FLAG(opt_json, json, 1)
FLAG(opt_no_obj, write_obj, 0)
FLAG(opt_no_vtk, write_vtk, 0)
FLAG(opt_no_svg, write_svg, 0)
FLAG(opt_cull, def.cull_concave, 1)
STORE(opt_csv, csv)

/* --format vtp|vtu|vtk[,...]: the VTK files of each frame (replacing the default vtp). */
static int opt_format(cli_run_options *o, const char *v, char *e)
{
    static const char *const names[] = {"vtp", "vtu", "vtk"};
    const char *p = v;
    int formats = 0;
    while (*p) {
        const char *comma = strchr(p, ',');
        const size_t len = comma ? (size_t)(comma - p) : strlen(p);
        int k, found = -1;
        for (k = 0; k < 3; k++)
            if (strlen(names[k]) == len && !strncmp(p, names[k], len)) found = k;
        if (found < 0)
            return bad_value("format", v, "is not vtp, vtu or vtk (or a list: vtp,vtk)", e);
        formats |= 1 << found;
        p += len + (comma != NULL);
    }
    if (!formats) return bad_value("format", v, "is not vtp, vtu or vtk (or a list: vtp,vtk)", e);
    o->formats = formats;
    return 0;
}

/* --vtk-legacy: the legacy .vtk too (added to --format's list after parsing, wherever it is). */
FLAG(opt_vtk_legacy, vtk_legacy, 1)

static int opt_fix(cli_run_options *o, const char *v, char *e)
{
    if (o->fix_count == CLI_MAX_ITEMS)
        return bad_value("fix", v, "is one too many (at most 32 --fix)", e);
    return cli_selection_parse(v, 1, o->fixes + o->fix_count++, e);
}

static int opt_force(cli_run_options *o, const char *v, char *e)
{
    const char *eq = strrchr(v, '=');
    cli_force *f = o->forces + o->force_count;
    if (o->force_count == CLI_MAX_ITEMS)
        return bad_value("force", v, "is one too many (at most 32 --force)", e);
    if (!eq || (size_t)(eq - v) >= sizeof f->text || cli_numbers(eq + 1, 3, f->f))
        return bad_value("force", v, "is not SELECTION=FX,FY,FZ", e);
    memcpy(f->text, v, (size_t)(eq - v)); /* the selection's terms point into its text */
    f->text[eq - v] = '\0';
    if (cli_selection_parse(f->text, 0, &f->where, e)) return -1;
    o->force_count++;
    return 0;
}

static int opt_tool(cli_run_options *o, const char *v, char *e)
{
    if (o->tool_count == CLI_MAX_ITEMS)
        return bad_value("tool", v, "is one too many (at most 32 --tool)", e);
    return cli_tool_parse(v, o->tools + o->tool_count++, e);
}

static int opt_tool_move(cli_run_options *o, const char *v, char *e)
{
    if (o->tool_count == 0) return bad_value("tool-move", v, "must come after a --tool", e);
    if (cli_numbers(v, 3, o->tools[o->tool_count - 1].move))
        return bad_value("tool-move", v, "is not DX,DY,DZ (three numbers)", e);
    return 0;
}

/* --grab X,Y,Z,R[,smooth|rigid]: the falloff last, smooth when not given. */
static int opt_grab(cli_run_options *o, const char *v, char *e)
{
    static const char *const want = "is not X,Y,Z,R[,smooth|rigid] (a point, a radius > 0)";
    cli_grab *g = o->grabs + o->grab_count;
    const char *comma = strrchr(v, ',');
    char numbers[256];
    double x[4];
    size_t len = strlen(v);
    if (o->grab_count == CLI_MAX_ITEMS)
        return bad_value("grab", v, "is one too many (at most 32 --grab)", e);
    memset(g, 0, sizeof *g);
    g->falloff = FBF_GRAB_SMOOTH;
    if (comma && (!strcmp(comma + 1, "smooth") || !strcmp(comma + 1, "rigid"))) {
        g->falloff = !strcmp(comma + 1, "rigid") ? FBF_GRAB_RIGID : FBF_GRAB_SMOOTH;
        len = (size_t)(comma - v);
    }
    if (len >= sizeof numbers) return bad_value("grab", v, want, e);
    memcpy(numbers, v, len);
    numbers[len] = '\0';
    if (cli_numbers(numbers, 4, x) || !(x[3] > 0)) return bad_value("grab", v, want, e);
    memcpy(g->point, x, sizeof g->point);
    g->radius = x[3];
    o->grab_count++;
    return 0;
}

static int opt_grab_move(cli_run_options *o, const char *v, char *e)
{
    if (o->grab_count == 0) return bad_value("grab-move", v, "must come after a --grab", e);
    if (cli_numbers(v, 3, o->grabs[o->grab_count - 1].move))
        return bad_value("grab-move", v, "is not DX,DY,DZ (three numbers)", e);
    return 0;
}

static int opt_gravity(cli_run_options *o, const char *v, char *e)
{
    return cli_numbers(v, 3, o->gravity)
               ? bad_value("gravity", v, "is not AX,AY,AZ (three numbers)", e) : 0;
}

static int opt_young(cli_run_options *o, const char *v, char *e)
{
    double y[3];
    if (cli_numbers(v, 3, y) == 0 || (cli_number(v, y) == 0 && (y[1] = y[2] = y[0], 1))) {
        if (y[0] > 0 && y[1] > 0 && y[2] > 0) return memcpy(o->def.young, y, sizeof y), 0;
    }
    return bad_value("young", v, "is not a number > 0 (Y or YX,YY,YZ)", e);
}

static int positive_or_zero(const char *name, const char *v, double *out, char *e)
{
    if (cli_number(v, out) || !(*out >= 0)) return bad_value(name, v, "is not a number >= 0", e);
    return 0;
}

static int opt_gamma(cli_run_options *o, const char *v, char *e)
{
    return positive_or_zero("surface-tension", v, &o->def.surface_tension, e);
}

static int opt_density(cli_run_options *o, const char *v, char *e)
{
    return positive_or_zero("density", v, &o->def.density, e);
}

static int opt_tolerance(cli_run_options *o, const char *v, char *e)
{
    return positive_or_zero("tolerance", v, &o->def.tolerance, e);
}

static int opt_cutoff(cli_run_options *o, const char *v, char *e)
{
    return positive_or_zero("fiber-cutoff", v, &o->def.fiber_cutoff, e);
}

static int opt_steps(cli_run_options *o, const char *v, char *e)
{
    return cli_integer(v, 1, 100000, &o->steps)
               ? bad_value("steps", v, "is not an integer 1 .. 100000", e) : 0;
}

static int opt_increments(cli_run_options *o, const char *v, char *e)
{
    return cli_integer(v, 1, 1000000, &o->increments)
               ? bad_value("increments", v, "is not an integer 1 .. 1000000", e) : 0;
}

static int opt_every(cli_run_options *o, const char *v, char *e)
{
    return cli_integer(v, 0, 100000, &o->every)
               ? bad_value("every", v, "is not an integer 0 .. 100000", e) : 0;
}

/* value among names[0..count-1] -> its index, else -1 */
static int pick(const char *v, const char *const *names, int count)
{
    int k;
    for (k = 0; k < count; k++)
        if (strcmp(v, names[k]) == 0) return k;
    return -1;
}

static int opt_mode(cli_run_options *o, const char *v, char *e)
{
    static const char *const names[] = {"linear", "nonlinear"};
    const int k = pick(v, names, 2);
    if (k < 0) return bad_value("mode", v, "is not linear or nonlinear", e);
    o->def.mode = k ? FBF_MODE_NONLINEAR : FBF_MODE_LINEAR;
    return 0;
}

static int opt_model(cli_run_options *o, const char *v, char *e)
{
    static const char *const names[] = {"fibers", "elastic"};
    const int k = pick(v, names, 2);
    if (k < 0) return bad_value("model", v, "is not fibers or elastic", e);
    o->def.model = k ? FBF_MODEL_ELASTIC : FBF_MODEL_FIBERS;
    return 0;
}

static int opt_modulus(cli_run_options *o, const char *v, char *e)
{
    if (cli_number(v, &o->def.elastic_modulus) || !(o->def.elastic_modulus > 0))
        return bad_value("modulus", v, "is not a number > 0 (E of --model elastic)", e);
    return 0;
}

/* --poisson: any number; the library says which it takes (0.5). */
static int opt_poisson(cli_run_options *o, const char *v, char *e)
{
    return cli_number(v, &o->def.poisson_ratio)
               ? bad_value("poisson", v, "is not a number (nu of --model elastic)", e) : 0;
}

static int opt_solver(cli_run_options *o, const char *v, char *e)
{
    int k;
    for (k = 0; fbf_solver_name((fbf_solver)k); k++)
        if (strcmp(v, fbf_solver_name((fbf_solver)k)) == 0)
            return o->def.solver = (fbf_solver)k, 0;
    return bad_value("solver", v, "is not auto, dense_lu, block, sparse or sparse_lu", e);
}

static int opt_stepping(cli_run_options *o, const char *v, char *e)
{
    static const char *const names[] = {"midpoint", "euler"};
    const int k = pick(v, names, 2);
    if (k < 0) return bad_value("stepping", v, "is not midpoint or euler", e);
    o->def.stepping = k ? FBF_STEPPING_EULER : FBF_STEPPING_MIDPOINT;
    return 0;
}

static int opt_volume(cli_run_options *o, const char *v, char *e)
{
    static const char *const names[] = {"exact", "paper"};
    const int k = pick(v, names, 2);
    if (k < 0) return bad_value("volume", v, "is not exact or paper", e);
    o->def.volume = k ? FBF_VOLUME_PAPER : FBF_VOLUME_EXACT;
    return 0;
}

static int opt_bc(cli_run_options *o, const char *v, char *e)
{
    static const char *const names[] = {"eliminate", "penalty"};
    const int k = pick(v, names, 2);
    if (k < 0) return bad_value("bc", v, "is not eliminate or penalty", e);
    o->def.bc = k ? FBF_BC_PENALTY : FBF_BC_ELIMINATE;
    return 0;
}

static int opt_up(cli_run_options *o, const char *v, char *e)
{
    static const char *const names[] = {"x", "y", "z"};
    const int k = pick(v, names, 3);
    if (k < 0) return bad_value("up", v, "is not x, y or z", e);
    o->up_axis = k;
    return 0;
}

static int opt_view(cli_run_options *o, const char *v, char *e)
{
    if (cli_numbers(v, 3, o->view) ||
        !(o->view[0] != 0 || o->view[1] != 0 || o->view[2] != 0))
        return bad_value("view", v, "is not VX,VY,VZ (three numbers, not all 0)", e);
    return 0;
}

static const option options[] = {
    {"mesh", 1, opt_mesh}, {"out", 1, opt_out}, {"name", 1, opt_name},
    {"fix", 1, opt_fix}, {"force", 1, opt_force}, {"gravity", 1, opt_gravity},
    {"young", 1, opt_young}, {"surface-tension", 1, opt_gamma}, {"density", 1, opt_density},
    {"tool", 1, opt_tool}, {"tool-move", 1, opt_tool_move}, {"grab", 1, opt_grab},
    {"grab-move", 1, opt_grab_move}, {"steps", 1, opt_steps},
    {"increments", 1, opt_increments}, {"every", 1, opt_every}, {"mode", 1, opt_mode},
    {"model", 1, opt_model}, {"modulus", 1, opt_modulus}, {"poisson", 1, opt_poisson},
    {"solver", 1, opt_solver}, {"stepping", 1, opt_stepping}, {"volume", 1, opt_volume},
    {"bc", 1, opt_bc}, {"tolerance", 1, opt_tolerance}, {"fiber-cutoff", 1, opt_cutoff},
    {"cull-concave", 0, opt_cull}, {"up", 1, opt_up}, {"view", 1, opt_view},
    {"units", 1, opt_units}, {"force-unit", 1, opt_force_unit},
    {"pressure-unit", 1, opt_pressure_unit}, {"no-obj", 0, opt_no_obj},
    {"no-vtk", 0, opt_no_vtk}, {"no-svg", 0, opt_no_svg}, {"quiet", 0, opt_quiet},
    {"json", 0, opt_json}, {"csv", 1, opt_csv}, {"format", 1, opt_format},
    {"vtk-legacy", 0, opt_vtk_legacy},
};
#define OPTION_COUNT ((int)(sizeof options / sizeof *options))

static const option *find(const char *name, size_t len)
{
    size_t k;
    for (k = 0; k < sizeof options / sizeof *options; k++)
        if (strlen(options[k].name) == len && strncmp(options[k].name, name, len) == 0)
            return options + k;
    return NULL;
}

static void defaults(cli_run_options *o)
{
    memset(o, 0, sizeof *o);
    o->def = fbf_default_body_def();
    /* the material of the Python package and of the paper's sphere, not the library's Y = 1,
     * gamma = 0 (under which a mesh in millimetres hung under gravity diverges) */
    o->def.young[0] = o->def.young[1] = o->def.young[2] = CLI_DEFAULT_YOUNG;
    o->def.surface_tension = CLI_DEFAULT_SURFACE_TENSION;
    o->def.density = CLI_DEFAULT_DENSITY;
    o->out_dir = "out";
    o->steps = o->increments = 1;
    o->up_axis = 2;
    o->write_obj = o->write_vtk = o->write_svg = 1;
    o->formats = CLI_FORMAT_VTP;
    o->view[0] = 0.35, o->view[1] = 1, o->view[2] = -0.25;
}

/* "unknown option '--yung'; did you mean --young?" (the nearest name by edit distance). */
static int unknown(const char *arg, const char *eq, char *e)
{
    const char *names[OPTION_COUNT], *near;
    const size_t len = eq ? (size_t)(eq - arg - 2) : strlen(arg + 2);
    int k;
    for (k = 0; k < OPTION_COUNT; k++) names[k] = options[k].name;
    near = cli_nearest(arg + 2, len, names, OPTION_COUNT);
    if (near) snprintf(e, CLI_MESSAGE, "unknown option '%.200s'; did you mean --%s?", arg, near);
    else snprintf(e, CLI_MESSAGE, "unknown option '%.200s' (the options: fiberfluid run --help)",
                  arg);
    return -1;
}

/* One argument (and its value, from "=" or the next argument); returns how many it used. */
static int one_(cli_run_options *o, int argc, char **argv, int i, char *e);

/* one_ with "--name: " before a message that does not name its option yet (a selection's). */
static int one(cli_run_options *o, int argc, char **argv, int i, char *e)
{
    const int used = one_(o, argc, argv, i, e);
    const char *eq = strchr(argv[i], '=');
    if (used < 0 && strncmp(e, "--", 2) != 0 && strncmp(argv[i], "--", 2) == 0 &&
        strncmp(e, "unknown option", 14) != 0) {
        char inner[CLI_MESSAGE];
        const int len = eq ? (int)(eq - argv[i]) : (int)strlen(argv[i]);
        snprintf(inner, sizeof inner, "%s", e);
        snprintf(e, CLI_MESSAGE, "%.*s: %.400s", len > 64 ? 64 : len, argv[i], inner);
    }
    return used;
}

static int one_(cli_run_options *o, int argc, char **argv, int i, char *e)
{
    const char *arg = argv[i], *eq = strchr(arg, '=');
    const option *opt;
    if (strncmp(arg, "--", 2) != 0) {
        if (o->mesh) return snprintf(e, CLI_MESSAGE, "unexpected argument '%s'", arg), -1;
        o->mesh = arg;
        return 1;
    }
    opt = find(arg + 2, eq ? (size_t)(eq - arg - 2) : strlen(arg + 2));
    if (!opt) return unknown(arg, eq, e);
    if (!opt->takes_value) {
        if (eq) return snprintf(e, CLI_MESSAGE, "--%s takes no value", opt->name), -1;
        return opt->set(o, NULL, e) ? -1 : 1;
    }
    if (eq) return opt->set(o, eq + 1, e) ? -1 : 1;
    if (i + 1 >= argc) return snprintf(e, CLI_MESSAGE, "--%s needs a value", opt->name), -1;
    return opt->set(o, argv[i + 1], e) ? -1 : 2;
}

int cli_run_parse(int argc, char **argv, cli_run_options *o, int *done)
{
    char error[CLI_MESSAGE];
    int i, used;
    defaults(o);
    *done = 0;
    o->argc = argc, o->argv = argv;
    for (i = 0; i < argc; i += used) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            cli_command_usage("run", stdout);
            *done = 1;
            return CLI_OK;
        }
        if ((used = one(o, argc, argv, i, error)) < 0) goto usage;
    }
    if (o->vtk_legacy) o->formats |= CLI_FORMAT_VTK;
    if (o->mesh) return CLI_OK;
    snprintf(error, sizeof error, "run needs --mesh FILE");
usage:
    return cli_usage_error("run", error);
}
