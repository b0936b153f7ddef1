/* Rigid tools from the command line: `plane:z=min,normal=0,0,1`, `plane:z=max+0.01`,
 * `plane:point=0,0,1,normal=0,0,-1`, `box:center=X,Y,Z,half=HX,HY,HZ`,
 * `sphere:center=X,Y,Z,radius=R`, each with optional `move=DX,DY,DZ` (the translation over the
 * whole run) and `friction=stick`. */
#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_VALUES 3

typedef struct key_value {
    char key[16];
    char value[96]; /* the numbers after '=' up to the next key */
} key_value;

const char *cli_tool_shape_name(fbf_tool_shape shape)
{
    return shape == FBF_TOOL_PLANE ? "plane" : shape == FBF_TOOL_BOX ? "box"
         : shape == FBF_TOOL_SPHERE ? "sphere" : "other";
}

/* Splits "k1=a,b,c,k2=d" into pairs: a new key starts at a comma followed by a letter. */
static int split(const char *s, key_value *kv, int max)
{
    int count = 0;
    while (*s) {
        const char *eq = strchr(s, '='), *next = eq;
        if (!eq || eq == s || count == max) return -1;
        while (*next && !(*next == ',' && ((next[1] >= 'a' && next[1] <= 'z') ||
                                           (next[1] >= 'A' && next[1] <= 'Z'))))
            next++;
        if ((size_t)(eq - s) >= sizeof kv->key || (size_t)(next - eq - 1) >= sizeof kv->value)
            return -1;
        memcpy(kv[count].key, s, (size_t)(eq - s));
        kv[count].key[eq - s] = '\0';
        memcpy(kv[count].value, eq + 1, (size_t)(next - eq - 1));
        kv[count].value[next - eq - 1] = '\0';
        count++;
        s = *next ? next + 1 : next;
    }
    return count;
}

/* "min", "max", "min-0.1", "max+0.01" or a number. */
static int anchor(const char *v, cli_tool *t, int axis)
{
    int side = strncmp(v, "min", 3) == 0 ? -1 : strncmp(v, "max", 3) == 0 ? 1 : 0;
    if (!side) return cli_number(v, &t->point[axis]);
    t->anchor_axis = axis, t->anchor_side = side, t->anchor_offset = 0;
    if (!t->has_normal) t->normal[axis] = -side; /* out of the solid, toward the body */
    return v[3] ? cli_number(v + 3, &t->anchor_offset) : 0;
}

static int set_key(cli_tool *t, const key_value *kv)
{
    const char *k = kv->key, *v = kv->value;
    if (!strcmp(k, "x") || !strcmp(k, "y") || !strcmp(k, "z")) {
        if (t->shape != FBF_TOOL_PLANE) return -1;
        t->has_point = 1;
        return anchor(v, t, k[0] - 'x');
    }
    if (!strcmp(k, "point") || !strcmp(k, "center"))
        return t->has_point = 1, cli_numbers(v, 3, t->point);
    if (!strcmp(k, "normal")) {
        if (cli_numbers(v, 3, t->normal)) return -1;
        t->has_normal = 1;
        return sqrt(t->normal[0] * t->normal[0] + t->normal[1] * t->normal[1] +
                    t->normal[2] * t->normal[2]) > 0 ? 0 : -1;
    }
    if (!strcmp(k, "half")) return cli_numbers(v, 3, t->half);
    if (!strcmp(k, "radius")) return cli_number(v, &t->radius);
    if (!strcmp(k, "move")) return cli_numbers(v, 3, t->move);
    if (!strcmp(k, "friction")) {
        if (!strcmp(v, "stick")) return t->friction = FBF_FRICTION_STICK, 0;
        return strcmp(v, "none") == 0 ? (t->friction = FBF_FRICTION_NONE, 0) : -1;
    }
    return -1;
}

static int complete(const cli_tool *t)
{
    const double n2 = t->normal[0] * t->normal[0] + t->normal[1] * t->normal[1] +
                      t->normal[2] * t->normal[2];
    if (!t->has_point) return 0;
    if (t->shape == FBF_TOOL_PLANE) return n2 > 0;
    if (t->shape == FBF_TOOL_BOX) return t->half[0] > 0 && t->half[1] > 0 && t->half[2] > 0;
    return t->radius > 0;
}

int cli_tool_parse(const char *spec, cli_tool *t, char *error)
{
    key_value kv[12];
    const char *colon = strchr(spec, ':');
    int count, i;
    memset(t, 0, sizeof *t);
    t->spec = spec, t->anchor_axis = -1;
    if (colon && !strncmp(spec, "plane:", 6)) t->shape = FBF_TOOL_PLANE;
    else if (colon && !strncmp(spec, "box:", 4)) t->shape = FBF_TOOL_BOX;
    else if (colon && !strncmp(spec, "sphere:", 7)) t->shape = FBF_TOOL_SPHERE;
    else goto bad;
    if ((count = split(colon + 1, kv, 12)) < 0) goto bad;
    for (i = 0; i < count; i++) /* normal first, so that x=min does not overwrite it */
        if (!strcmp(kv[i].key, "normal") && set_key(t, kv + i)) goto bad;
    for (i = 0; i < count; i++)
        if (strcmp(kv[i].key, "normal") && set_key(t, kv + i)) goto bad;
    if (complete(t)) return 0;
bad:
    snprintf(error, CLI_MESSAGE, "bad tool '%s' (plane:z=V|min[-D]|max[+D][,normal=NX,NY,NZ] or "
             "plane:point=X,Y,Z,normal=..., box:center=X,Y,Z,half=HX,HY,HZ, "
             "sphere:center=X,Y,Z,radius=R; optional move=DX,DY,DZ, friction=stick)", spec);
    return -1;
}

void cli_tool_resolve(cli_tool *t, int n, const double *xyz)
{
    const int a = t->anchor_axis;
    double lo, hi;
    int i;
    if (a < 0) return;
    lo = hi = xyz[a];
    for (i = 0; i < n; i++) lo = fmin(lo, xyz[3 * i + a]), hi = fmax(hi, xyz[3 * i + a]);
    t->point[a] = (t->anchor_side < 0 ? lo : hi) + t->anchor_offset;
}

/* The rotation taking the frame's +z to the unit normal (the plane's solid is z <= 0). */
static void rotation_to(const double normal[3], double q[4])
{
    const double len = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    const double n[3] = {normal[0] / len, normal[1] / len, normal[2] / len};
    double w = 1 + n[2], s;
    if (w < 1e-12) { /* n = -z: half a turn about x */
        q[0] = 1, q[1] = q[2] = q[3] = 0;
        return;
    }
    q[0] = -n[1], q[1] = n[0], q[2] = 0, q[3] = w; /* (z x n, 1 + z.n), normalised */
    s = sqrt(q[0] * q[0] + q[1] * q[1] + q[3] * q[3]);
    q[0] /= s, q[1] /= s, q[3] /= s;
}

void cli_tool_pose(const cli_tool *t, int s, int steps, double position[3], double rotation[4])
{
    int k;
    for (k = 0; k < 3; k++) position[k] = t->point[k] + t->move[k] * s / steps;
    if (t->shape == FBF_TOOL_PLANE) rotation_to(t->normal, rotation);
    else rotation[0] = rotation[1] = rotation[2] = 0, rotation[3] = 1;
}

fbf_tool_def cli_tool_def(const cli_tool *t)
{
    fbf_tool_def def = fbf_default_tool_def();
    int k;
    def.shape = t->shape;
    def.friction = t->friction;
    def.radius = t->radius;
    for (k = 0; k < 3; k++) def.half_extents[k] = t->half[k];
    cli_tool_pose(t, 0, 1, def.position, def.rotation);
    return def;
}

void cli_grab_displacement(const cli_grab *grab, int s, int steps, double d[3])
{
    int k;
    for (k = 0; k < 3; k++) d[k] = grab->move[k] * s / steps;
}
