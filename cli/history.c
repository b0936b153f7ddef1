/* The per-step history of `fiberfluid run` (--json "history", --csv FILE): one row per step,
 * step 0 (before the first step) included. The columns and their exact floating-point
 * operations are the schema shared with Python's History (docs/cli.md), so that the same press
 * through both gives the same numbers bit for bit. */
#include "cli.h"
#include "run_state.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *const body_keys[HISTORY_COLUMNS] = {"load", "pressure", "volume",
                                                        "volume_ratio", "max_u"};
static const char *const tool_keys[HISTORY_TOOL_COLUMNS] = {"travel", "fx", "fy", "fz",
                                                             "force", "area", "active"};
#define TOOL_ACTIVE 6 /* the integer column */

int history_width(const run_state *s)
{
    return HISTORY_COLUMNS + HISTORY_TOOL_COLUMNS * s->o->tool_count;
}

/* max over the vertices of sqrt((u0 u0 + u1 u1) + u2 u2), left to right (no FMA under -std=c99) */
static double max_u(const run_state *s)
{
    double best = 0;
    int i;
    for (i = 0; i < s->n; i++) {
        const double *u = s->disp + 3 * i, m = sqrt((u[0] * u[0] + u[1] * u[1]) + u[2] * u[2]);
        if (m > best) best = m;
    }
    return best;
}

static double norm3(const double v[3])
{
    return sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]);
}

static int tool_columns(run_state *s, int step, int t, double *row)
{
    fbf_tool_contact c;
    double p[3], q[4], d[3];
    int k;
    if (fbf_body_get_tool_contact(s->body, s->tool_ids[t], &c) != FBF_OK ||
        fbf_body_get_tool_pose(s->body, s->tool_ids[t], p, q) != FBF_OK)
        return -1;
    if (step == 0) memcpy(s->tool_start + 3 * t, p, sizeof p);
    for (k = 0; k < 3; k++) d[k] = p[k] - s->tool_start[3 * t + k];
    row[0] = norm3(d);
    row[1] = c.force[0], row[2] = c.force[1], row[3] = c.force[2];
    row[4] = norm3(c.force);
    row[5] = c.area;
    row[TOOL_ACTIVE] = c.active_vertices;
    return 0;
}

int history_record(run_state *s, int step)
{
    double *row = s->history + (size_t)step * history_width(s);
    const double V = fbf_body_get_volume(s->body);
    int t;
    row[0] = (double)step / s->o->steps;
    row[1] = fbf_body_get_pressure(s->body);
    row[2] = V;
    row[3] = V / fbf_body_get_rest_volume(s->body);
    row[4] = max_u(s);
    for (t = 0; t < s->o->tool_count; t++)
        if (tool_columns(s, step, t, row + HISTORY_COLUMNS + HISTORY_TOOL_COLUMNS * t)) return -1;
    s->history_rows = step + 1;
    return 0;
}

double history_time(const run_state *s, int step)
{
    const double *row = s->history + (size_t)step * history_width(s);
    int t;
    for (t = 0; t < s->o->tool_count; t++) {
        const double *m = s->o->tools[t].move;
        if (m[0] != 0 || m[1] != 0 || m[2] != 0)
            return row[HISTORY_COLUMNS + HISTORY_TOOL_COLUMNS * t];
    }
    return row[0];
}

/* Column c's key (tool columns as tool<t>_<key>) into buf. */
static const char *key(int c, char *buf, size_t size)
{
    if (c < HISTORY_COLUMNS) return body_keys[c];
    c -= HISTORY_COLUMNS;
    snprintf(buf, size, "tool%d_%s", c / HISTORY_TOOL_COLUMNS, tool_keys[c % HISTORY_TOOL_COLUMNS]);
    return buf;
}

static int is_integer(int c)
{
    return c >= HISTORY_COLUMNS && (c - HISTORY_COLUMNS) % HISTORY_TOOL_COLUMNS == TOOL_ACTIVE;
}

void history_json(cli_json *j, const run_state *s)
{
    const int w = history_width(s);
    char buf[64];
    int r, c;
    json_key(j, "history");
    json_open(j, NULL, '[');
    for (r = 0; r < s->history_rows; r++) {
        const double *row = s->history + (size_t)r * w;
        json_open(j, NULL, '{');
        json_key(j, "step"), json_int(j, r);
        for (c = 0; c < w; c++) {
            json_key(j, key(c, buf, sizeof buf));
            if (is_integer(c)) json_int(j, (long long)row[c]);
            else json_number(j, row[c]);
        }
        json_close(j, '}');
    }
    json_close(j, ']');
}

int history_csv(const run_state *s, const char *path)
{
    const int w = history_width(s);
    FILE *out;
    char buf[64];
    int r, c, bad;
    errno = 0;
    if (!(out = fopen(path, "w"))) return -1;
    fputs("step", out);
    for (c = 0; c < w; c++) fprintf(out, ",%s", key(c, buf, sizeof buf));
    fputc('\n', out);
    for (r = 0; r < s->history_rows; r++) {
        const double *row = s->history + (size_t)r * w;
        fprintf(out, "%d", r);
        for (c = 0; c < w; c++) {
            if (is_integer(c)) fprintf(out, ",%d", (int)row[c]);
            else if (isfinite(row[c])) fprintf(out, ",%.17g", row[c]);
            else fputc(',', out); /* NaN and infinities empty, as null in the JSON */
        }
        fputc('\n', out);
    }
    bad = ferror(out);
    return fclose(out) == 0 && !bad ? 0 : -1;
}
