/* `fiberfluid run --json`: the summary on stdout. */
#include "cli.h"
#include "run_state.h"

#include <math.h>
#include <string.h>

static void json_tools(cli_json *j, const run_state *s)
{
    int t;
    json_key(j, "tools");
    json_open(j, NULL, '[');
    for (t = 0; t < s->o->tool_count; t++) {
        fbf_tool_contact c;
        double p[3], q[4];
        memset(&c, 0, sizeof c);
        (void)fbf_body_get_tool_contact(s->body, s->tool_ids[t], &c);
        cli_tool_pose(s->o->tools + t, s->step, s->o->steps, p, q);
        json_open(j, NULL, '{');
        json_key(j, "id"), json_int(j, t);
        json_key(j, "shape"), json_string(j, cli_tool_shape_name(s->o->tools[t].shape));
        json_key(j, "position"), json_vector(j, p);
        json_key(j, "force"), json_vector(j, c.force);
        json_key(j, "push"), json_number(j, s->tool_force[s->step * s->o->tool_count + t]);
        json_key(j, "active_vertices"), json_int(j, c.active_vertices);
        json_key(j, "area"), json_number(j, c.area);
        json_key(j, "mean_pressure"), json_number(j, c.mean_pressure);
        json_close(j, '}');
    }
    json_close(j, ']');
}

static void json_grabs(cli_json *j, const run_state *s)
{
    int g;
    json_key(j, "grabs");
    json_open(j, NULL, '[');
    for (g = 0; g < s->o->grab_count; g++) {
        const cli_grab *grab = s->o->grabs + g;
        double f[3] = {0, 0, 0}, d[3];
        int count = 0;
        (void)fbf_body_get_grab_force(s->body, s->grab_ids[g], f);
        (void)fbf_body_get_grab_vertices(s->body, s->grab_ids[g], 0, NULL, NULL, &count);
        cli_grab_displacement(grab, s->step, s->o->steps, d);
        json_open(j, NULL, '{');
        json_key(j, "id"), json_int(j, g);
        json_key(j, "point"), json_vector(j, grab->point);
        json_key(j, "radius"), json_number(j, grab->radius);
        json_key(j, "falloff"), json_string(j, grab->falloff == FBF_GRAB_RIGID ? "rigid"
                                                                                : "smooth");
        json_key(j, "vertices"), json_int(j, count);
        json_key(j, "displacement"), json_vector(j, d);
        json_key(j, "force"), json_vector(j, f);
        json_close(j, '}');
    }
    json_close(j, ']');
}

static void json_state(cli_json *j, const run_state *s)
{
    double total[3] = {0, 0, 0};
    int i, k, v;
    const double m = run_max_displacement(s, &v);
    const double V0 = fbf_body_get_rest_volume(s->body), V = fbf_body_get_volume(s->body);
    for (i = 0; i < s->n; i++)
        for (k = 0; k < 3; k++) total[k] += s->reaction[3 * i + k];
    json_key(j, "fixed_vertices"), json_int(j, s->fixed_count);
    json_key(j, "fibers"), json_int(j, fbf_body_get_fiber_count(s->body));
    json_key(j, "steps_done"), json_int(j, s->step);
    json_key(j, "increments"), json_int(j, s->increments);
    json_key(j, "rejected_increments"), json_int(j, s->rejected);
    json_key(j, "tool_blocked_vertices"), json_int(j, s->blocked);
    json_key(j, "tool_blocked_depth"), json_number(j, s->blocked_depth);
    json_key(j, "pressure"), json_number(j, fbf_body_get_pressure(s->body));
    json_key(j, "volume"), json_number(j, V);
    json_key(j, "rest_volume"), json_number(j, V0);
    json_key(j, "volume_ratio"), json_number(j, V / V0);
    json_key(j, "max_displacement"), json_number(j, m);
    json_key(j, "max_displacement_vertex"), json_int(j, v);
    json_key(j, "reaction_total"), json_vector(j, total);
    json_tools(j, s);
    json_grabs(j, s);
}

void run_summary_json(const run_state *s)
{
    cli_json j;
    int i;
    json_open(&j, stdout, '{');
    json_key(&j, "status"), json_string(&j, s->exit_code ? "error" : "ok");
    json_key(&j, "exit_code"), json_int(&j, s->exit_code);
    json_key(&j, "version"), json_string(&j, fbf_version_string());
    if (s->exit_code) {
        json_key(&j, "error"), json_string(&j, s->what);
        json_key(&j, "status_code"), json_int(&j, (long long)s->status);
        json_key(&j, "status_text"), json_string(&j, fbf_status_string(s->status));
        json_key(&j, "message"), json_string(&j, s->message);
        if (s->hint) json_key(&j, "hint"), json_string(&j, s->hint);
        /* failures after the first (a .pvd or the --csv not written): text, "; " between */
        if (s->also[0]) json_key(&j, "also_failed"), json_string(&j, s->also);
    }
    json_key(&j, "mesh"), json_string(&j, s->o->mesh);
    json_key(&j, "vertices"), json_int(&j, s->n);
    json_key(&j, "triangles"), json_int(&j, s->nt);
    json_key(&j, "steps"), json_int(&j, s->o->steps);
    json_key(&j, "increments_per_step"), json_int(&j, s->o->increments);
    json_key(&j, "model"),
        json_string(&j, s->o->def.model == FBF_MODEL_ELASTIC ? "elastic" : "fibers");
    inputs_json(&j, s);
    if (s->body && s->pressure) json_state(&j, s);
    history_json(&j, s); /* [] before the mesh is read */
    json_key(&j, "time_seconds"), json_number(&j, s->seconds);
    json_key(&j, "timings");
    json_open(&j, NULL, '{');
    json_key(&j, "assembly"), json_number(&j, s->timings.assembly);
    json_key(&j, "factor"), json_number(&j, s->timings.factor);
    json_key(&j, "solve"), json_number(&j, s->timings.solve);
    json_close(&j, '}');
    json_key(&j, "files");
    json_open(&j, NULL, '[');
    for (i = 0; i < s->file_count; i++) json_string(&j, s->files[i]);
    json_close(&j, ']');
    if (s->files_unlisted) json_key(&j, "files_unlisted"), json_int(&j, s->files_unlisted);
    json_close(&j, '}');
}

/* ---- the inputs ------------------------------------------------------------------------------- */

static void string_or_null(cli_json *j, const char *s)
{
    if (s) json_string(j, s);
    else json_number(j, NAN); /* null */
}

static void json_material(cli_json *j, const fbf_body_def *d)
{
    json_key(j, "material");
    json_open(j, NULL, '{');
    json_key(j, "model"), json_string(j, d->model == FBF_MODEL_ELASTIC ? "elastic" : "fibers");
    json_key(j, "young"), json_vector(j, d->young);
    json_key(j, "surface_tension"), json_number(j, d->surface_tension);
    json_key(j, "density"), json_number(j, d->density);
    json_key(j, "elastic_modulus"), json_number(j, d->elastic_modulus);
    json_key(j, "poisson_ratio"), json_number(j, d->poisson_ratio);
    json_close(j, '}');
}

static void json_scheme(cli_json *j, const fbf_body_def *d)
{
    const char *solver = fbf_solver_name(d->solver);
    json_key(j, "mode"), json_string(j, d->mode == FBF_MODE_NONLINEAR ? "nonlinear" : "linear");
    json_key(j, "solver"), json_string(j, solver ? solver : "?");
    json_key(j, "stepping"), json_string(j, d->stepping == FBF_STEPPING_EULER ? "euler"
                                                                               : "midpoint");
    json_key(j, "volume"), json_string(j, d->volume == FBF_VOLUME_PAPER ? "paper" : "exact");
    json_key(j, "bc"), json_string(j, d->bc == FBF_BC_PENALTY ? "penalty" : "eliminate");
    json_key(j, "tolerance"), json_number(j, d->tolerance);
    json_key(j, "fiber_cutoff"), json_number(j, d->fiber_cutoff);
    json_key(j, "cull_concave"), json_int(j, d->cull_concave);
}

static void json_loads(cli_json *j, const cli_run_options *o)
{
    int k;
    json_key(j, "gravity"), json_vector(j, o->gravity);
    json_key(j, "fixes");
    json_open(j, NULL, '[');
    for (k = 0; k < o->fix_count; k++) json_string(j, o->fixes[k].spec);
    json_close(j, ']');
    json_key(j, "forces");
    json_open(j, NULL, '[');
    for (k = 0; k < o->force_count; k++) {
        json_open(j, NULL, '{');
        json_key(j, "selection"), json_string(j, o->forces[k].text);
        json_key(j, "force"), json_vector(j, o->forces[k].f);
        json_close(j, '}');
    }
    json_close(j, ']');
}

/* The tools as given and as placed (a min/max anchor resolved on the mesh once it is read). */
static void json_tool_specs(cli_json *j, const cli_run_options *o)
{
    int k;
    json_key(j, "tools");
    json_open(j, NULL, '[');
    for (k = 0; k < o->tool_count; k++) {
        const cli_tool *t = o->tools + k;
        json_open(j, NULL, '{');
        json_key(j, "spec"), json_string(j, t->spec);
        json_key(j, "shape"), json_string(j, cli_tool_shape_name(t->shape));
        json_key(j, t->shape == FBF_TOOL_PLANE ? "point" : "center"), json_vector(j, t->point);
        if (t->shape == FBF_TOOL_PLANE) json_key(j, "normal"), json_vector(j, t->normal);
        if (t->shape == FBF_TOOL_BOX) json_key(j, "half"), json_vector(j, t->half);
        if (t->shape == FBF_TOOL_SPHERE) json_key(j, "radius"), json_number(j, t->radius);
        json_key(j, "move"), json_vector(j, t->move);
        json_key(j, "friction"), json_string(j, t->friction == FBF_FRICTION_STICK ? "stick"
                                                                                   : "none");
        json_close(j, '}');
    }
    json_close(j, ']');
    json_key(j, "grabs");
    json_open(j, NULL, '[');
    for (k = 0; k < o->grab_count; k++) {
        const cli_grab *g = o->grabs + k;
        json_open(j, NULL, '{');
        json_key(j, "point"), json_vector(j, g->point);
        json_key(j, "radius"), json_number(j, g->radius);
        json_key(j, "falloff"), json_string(j, g->falloff == FBF_GRAB_RIGID ? "rigid" : "smooth");
        json_key(j, "move"), json_vector(j, g->move);
        json_close(j, '}');
    }
    json_close(j, ']');
}

static void json_outputs(cli_json *j, const cli_run_options *o)
{
    static const char *const names[] = {"vtp", "vtu", "vtk"};
    int k;
    json_key(j, "units");
    json_open(j, NULL, '{');
    json_key(j, "length"), string_or_null(j, o->length_unit);
    json_key(j, "force"), string_or_null(j, o->force_unit);
    json_key(j, "pressure"), string_or_null(j, o->pressure_unit);
    json_close(j, '}');
    json_key(j, "up"), json_string(j, o->up_axis == 0 ? "x" : o->up_axis == 1 ? "y" : "z");
    json_key(j, "out"), json_string(j, o->out_dir);
    json_key(j, "formats");
    json_open(j, NULL, '[');
    for (k = 0; k < 3; k++)
        if (o->write_vtk && (o->formats & (1 << k))) json_string(j, names[k]);
    json_close(j, ']');
    json_key(j, "csv"), string_or_null(j, o->csv);
}

void inputs_json(cli_json *j, const run_state *s)
{
    const cli_run_options *o = s->o;
    int k;
    json_key(j, "inputs");
    json_open(j, NULL, '{');
    json_key(j, "command");
    json_open(j, NULL, '[');
    json_string(j, "fiberfluid"), json_string(j, "run");
    for (k = 0; k < o->argc; k++) json_string(j, o->argv[k]);
    json_close(j, ']');
    json_key(j, "version"), json_string(j, fbf_version_string());
    json_key(j, "mesh"), json_string(j, o->mesh);
    json_material(j, &o->def);
    json_scheme(j, &o->def);
    json_key(j, "steps"), json_int(j, o->steps);
    json_key(j, "increments"), json_int(j, o->increments);
    json_key(j, "every"), json_int(j, o->every);
    json_loads(j, o);
    json_tool_specs(j, o);
    json_outputs(j, o);
    json_close(j, '}');
}
