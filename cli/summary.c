/* `fiberfluid run --json`: the summary on stdout. */
#include "cli.h"
#include "run_state.h"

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
    }
    json_key(&j, "mesh"), json_string(&j, s->o->mesh);
    json_key(&j, "vertices"), json_int(&j, s->n);
    json_key(&j, "triangles"), json_int(&j, s->nt);
    json_key(&j, "steps"), json_int(&j, s->o->steps);
    json_key(&j, "increments_per_step"), json_int(&j, s->o->increments);
    json_key(&j, "model"),
        json_string(&j, s->o->def.model == FBF_MODEL_ELASTIC ? "elastic" : "fibers");
    if (s->body && s->pressure) json_state(&j, s);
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
    json_close(&j, '}');
}
