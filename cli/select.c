/* Vertex selections: `z>15.6`, `x<-3&y>0`, `top`, `bottom=0.1`, `index:0,5,7-9`,
 * `nearest:0,0,1`, `all`, each with an optional axes suffix `:xz` (cli.h). */
#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_BAND 0.05 /* top, bottom: within 5 % of the extent */

static int axis_of(char c)
{
    return c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1;
}

/* The ":xyz" suffix: the part after the last ':' when it is only x, y and z. */
static const char *axes_suffix(const char *spec, unsigned *axes)
{
    const char *colon = strrchr(spec, ':'), *c;
    if (!colon || !colon[1]) return NULL;
    for (c = colon + 1; *c; c++)
        if (axis_of(*c) < 0) return NULL;
    for (*axes = 0, c = colon + 1; *c; c++) *axes |= 1u << axis_of(*c);
    return colon;
}

/* Copies [s, end) into buf (size n); -1 when it does not fit. */
static int copy_part(const char *s, const char *end, char *buf, size_t n)
{
    if ((size_t)(end - s) >= n) return -1;
    memcpy(buf, s, (size_t)(end - s));
    buf[end - s] = '\0';
    return 0;
}

static int index_list_ok(const char *s, const char *end)
{
    int digits = 0;
    for (; s < end; s++) {
        if (*s >= '0' && *s <= '9') digits++;
        else if ((*s == ',' || *s == '-') && digits) digits = 0;
        else return 0;
    }
    return digits > 0;
}

static int band(const char *text, const char *word, cli_term_kind kind, cli_term *t)
{
    const size_t n = strlen(word);
    if (strncmp(text, word, n) != 0 || (text[n] && text[n] != '=')) return 0;
    t->kind = kind, t->value = DEFAULT_BAND;
    if (text[n] == '=' && (cli_number(text + n + 1, &t->value) || !(t->value >= 0)))
        return -1;
    return 1;
}

/* One term in [s, end). */
static int parse_term(const char *s, const char *end, cli_term *t, char *error)
{
    char text[128];
    int r;
    if (copy_part(s, end, text, sizeof text)) goto bad;
    memset(t, 0, sizeof *t);
    if (strcmp(text, "all") == 0) return t->kind = TERM_ALL, 0;
    if ((r = band(text, "top", TERM_TOP, t)) || (r = band(text, "bottom", TERM_BOTTOM, t)))
        return r > 0 ? 0 : (snprintf(error, CLI_MESSAGE, "'%s': a fraction >= 0 after '='",
                                     text), -1);
    if (strncmp(text, "index:", 6) == 0) {
        t->kind = TERM_INDEX, t->list = s + 6, t->list_end = end;
        if (index_list_ok(t->list, end)) return 0;
        goto bad;
    }
    if (strncmp(text, "nearest:", 8) == 0) {
        t->kind = TERM_NEAREST;
        if (cli_numbers(text + 8, 3, t->point) == 0) return 0;
        goto bad;
    }
    if (axis_of(text[0]) >= 0 && (text[1] == '<' || text[1] == '>')) {
        t->axis = axis_of(text[0]);
        t->kind = text[1] == '<' ? TERM_LESS : TERM_GREATER;
        if (cli_number(text + 2 + (text[2] == '='), &t->value) == 0) return 0;
    }
bad:
    snprintf(error, CLI_MESSAGE, "bad selection term '%.*s' (x<V, z>V, top[=F], bottom[=F], "
             "index:I,J,K-L, nearest:X,Y,Z, all)", (int)(end - s), s);
    return -1;
}

int cli_selection_parse(const char *spec, int allow_axes, cli_selection *out, char *error)
{
    const char *end, *s = spec;
    memset(out, 0, sizeof *out);
    out->spec = spec;
    out->axes = FBF_AXIS_ALL;
    end = axes_suffix(spec, &out->axes);
    if (end && !allow_axes) {
        snprintf(error, CLI_MESSAGE, "'%s': no axes suffix here", spec);
        return -1;
    }
    if (!end) end = spec + strlen(spec);
    while (s < end) {
        const char *amp = memchr(s, '&', (size_t)(end - s));
        const char *stop = amp ? amp : end;
        if (out->term_count == CLI_MAX_TERMS) {
            snprintf(error, CLI_MESSAGE, "'%s': at most %d terms", spec, CLI_MAX_TERMS);
            return -1;
        }
        if (parse_term(s, stop, out->terms + out->term_count++, error)) return -1;
        s = amp ? amp + 1 : end;
    }
    if (out->term_count == 0) {
        snprintf(error, CLI_MESSAGE, "empty selection '%s'", spec);
        return -1;
    }
    return 0;
}

/* ---- applying -------------------------------------------------------------------------------- */

static void extent(int n, const double *xyz, int axis, double *lo, double *hi)
{
    int i;
    *lo = *hi = xyz[axis];
    for (i = 0; i < n; i++) *lo = fmin(*lo, xyz[3 * i + axis]), *hi = fmax(*hi, xyz[3 * i + axis]);
}

static int nearest(int n, const double *xyz, const double p[3])
{
    double best = INFINITY;
    int i, k, at = 0;
    for (i = 0; i < n; i++) {
        double d = 0;
        for (k = 0; k < 3; k++) d += (xyz[3 * i + k] - p[k]) * (xyz[3 * i + k] - p[k]);
        if (d < best) best = d, at = i;
    }
    return at;
}

/* keep[i] &= the index list's vertices. */
static int apply_index(const cli_term *t, int n, unsigned char *keep, char *error)
{
    unsigned char *in = calloc((size_t)n, 1);
    const char *s = t->list;
    int i;
    if (!in) return snprintf(error, CLI_MESSAGE, "out of memory"), -1;
    while (s < t->list_end) {
        char *e;
        long a = strtol(s, &e, 10), b = a;
        if (*e == '-' && e < t->list_end) b = strtol(e + 1, &e, 10);
        if (a < 0 || b < a || b >= n) {
            snprintf(error, CLI_MESSAGE, "index %ld%s%.0ld out of range (the mesh has %d "
                     "vertices, 0 .. %d)", a, b != a ? "-" : "", b != a ? b : 0L, n, n - 1);
            free(in);
            return -1;
        }
        for (; a <= b; a++) in[a] = 1;
        s = e + 1;
    }
    for (i = 0; i < n; i++) keep[i] &= in[i];
    free(in);
    return 0;
}

static int apply_term(const cli_term *t, int n, const double *xyz, int up, unsigned char *keep,
                      char *error)
{
    double lo, hi;
    int i, at;
    switch (t->kind) {
    case TERM_INDEX: return apply_index(t, n, keep, error);
    case TERM_NEAREST:
        at = nearest(n, xyz, t->point);
        for (i = 0; i < n; i++) keep[i] &= i == at;
        return 0;
    case TERM_TOP: case TERM_BOTTOM:
        extent(n, xyz, up, &lo, &hi);
        for (i = 0; i < n; i++)
            keep[i] &= t->kind == TERM_TOP ? xyz[3 * i + up] >= hi - t->value * (hi - lo)
                                           : xyz[3 * i + up] <= lo + t->value * (hi - lo);
        return 0;
    case TERM_LESS: case TERM_GREATER:
        for (i = 0; i < n; i++)
            keep[i] &= t->kind == TERM_LESS ? xyz[3 * i + t->axis] < t->value
                                            : xyz[3 * i + t->axis] > t->value;
        return 0;
    default: return 0;
    }
}

int cli_selection_apply(const cli_selection *sel, int n, const double *xyz, int up_axis,
                        unsigned char *mark, char *error)
{
    unsigned char *keep = malloc((size_t)n);
    int i, k, count = 0;
    if (!keep) return snprintf(error, CLI_MESSAGE, "out of memory"), -1;
    memset(keep, 1, (size_t)n);
    for (k = 0; k < sel->term_count; k++)
        if (apply_term(sel->terms + k, n, xyz, up_axis, keep, error)) {
            free(keep);
            return -1;
        }
    for (i = 0; i < n; i++) {
        if (keep[i]) mark[i] = 1;
        count += keep[i];
    }
    free(keep);
    return count;
}
