/* Vertex selections by words (fbf_select_vertices): `z>15.6`, `x<-3&y>0`, `top`, `bottom=0.1`,
 * `index:0,5,7-9`, `nearest:0,0,1`, `all`, each with an optional axes suffix `:xz`. The grammar
 * of the command line's --fix and --force (cli/select.c is a wrapper over this file), so that
 * the Python package and any host select exactly the vertices the command line does.
 *
 * No allocation: the output marks are also the scratch of an index list (bit 1 of a mark says
 * "listed", bit 0 "every term so far holds"). */
#include "common.h"

#include <float.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_TERMS 4       /* terms joined by & */
#define MAX_TERM_TEXT 128 /* characters of one term */
#define DEFAULT_BAND 0.05 /* top, bottom: within 5 % of the extent */
#define MAX_NUMBER_TEXT 64 /* characters of one number */

typedef enum term_kind { TERM_LESS, TERM_GREATER, TERM_TOP, TERM_BOTTOM, TERM_INDEX,
                         TERM_NEAREST, TERM_ALL } term_kind;

typedef struct term {
    term_kind kind;
    int axis, inclusive;          /* TERM_LESS, TERM_GREATER: <= and >= */
    double value, point[3];
    const char *list, *list_end; /* TERM_INDEX: into the spec */
} term;

typedef struct message {
    char *buf;
    size_t size;
} message;

static int axis_of(char c)
{
    return c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1;
}

/* A decimal number at s, whatever the process's locale: its characters (digits, sign, '.',
 * exponent; no space, no inf or nan) are copied with '.' turned into the locale's decimal point,
 * which strtod reads. Returns the characters read, 0 when none form a finite number. */
static size_t c_number(const char *s, double *out)
{
    const char *point = localeconv()->decimal_point;
    char text[MAX_NUMBER_TEXT], *end;
    const size_t n = strspn(s, "0123456789+-.eE");
    const size_t point_len = point && *point ? strlen(point) : 1;
    size_t k, at = 0, used, dots = 0;
    for (k = 0; k < n; k++) dots += s[k] == '.';
    if (n == 0 || n + dots * point_len >= sizeof text) return 0;
    for (k = 0; k < n; k++) {
        if (s[k] == '.' && point && *point) memcpy(text + at, point, point_len), at += point_len;
        else text[at++] = s[k];
    }
    text[at] = '\0';
    *out = strtod(text, &end);
    if (end == text || !isfinite(*out)) return 0; /* an overflow is HUGE_VAL */
    used = (size_t)(end - text);
    for (k = 0, at = 0; at < used; k++) at += s[k] == '.' ? point_len : 1; /* back to s */
    return k;
}

/* A whole finite number. */
static int number(const char *s, double *out)
{
    const size_t n = c_number(s, out);
    return n > 0 && s[n] == '\0' ? 0 : -1;
}

/* count numbers separated by commas, nothing after the last. */
static int numbers(const char *s, int count, double *out)
{
    int k;
    for (k = 0; k < count; k++) {
        const size_t n = c_number(s, out + k);
        if (n == 0 || (k + 1 < count ? s[n] != ',' : s[n] != '\0')) return -1;
        s += n + 1;
    }
    return 0;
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

/* I,J,K-L: numbers joined by ',', each optionally a range I-J (one '-'). */
static int index_list_ok(const char *s, const char *end)
{
    int digits = 0, in_range = 0;
    for (; s < end; s++) {
        if (*s >= '0' && *s <= '9') digits++;
        else if (*s == ',' && digits) digits = 0, in_range = 0;
        else if (*s == '-' && digits && !in_range) digits = 0, in_range = 1;
        else return 0;
    }
    return digits > 0;
}

/* Each range I-J of a well-formed list runs upwards (part of the grammar: 5-3 is refused
 * without positions too). */
static fbf_status index_ranges_upward(const char *s, const char *end, message m)
{
    while (s < end) {
        char *e;
        const long a = strtol(s, &e, 10);
        long b = a;
        if (*e == '-' && e < end) b = strtol(e + 1, &e, 10);
        if (b < a) {
            fbf__message(m.buf, m.size, "index range %ld-%ld runs backwards", a, b);
            return FBF_E_INVALID_ARGUMENT;
        }
        s = e + 1;
    }
    return FBF_OK;
}

/* `top`, `top=F`: 1 when text is the word (t set), 0 when it is not, -1 for a bad fraction. */
static int band(const char *text, const char *word, term_kind kind, term *t)
{
    const size_t n = strlen(word);
    if (strncmp(text, word, n) != 0 || (text[n] && text[n] != '=')) return 0;
    t->kind = kind, t->value = DEFAULT_BAND;
    if (text[n] == '=' && (number(text + n + 1, &t->value) || !(t->value >= 0))) return -1;
    return 1;
}

/* One term in [s, end). */
static fbf_status parse_term(const char *s, const char *end, term *t, message m)
{
    char text[MAX_TERM_TEXT];
    int r;
    if ((size_t)(end - s) >= sizeof text) goto bad;
    memcpy(text, s, (size_t)(end - s));
    text[end - s] = '\0';
    memset(t, 0, sizeof *t);
    if (strcmp(text, "all") == 0) return t->kind = TERM_ALL, FBF_OK;
    if ((r = band(text, "top", TERM_TOP, t)) || (r = band(text, "bottom", TERM_BOTTOM, t))) {
        if (r > 0) return FBF_OK;
        fbf__message(m.buf, m.size, "'%s': a fraction >= 0 after '='", text);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (strncmp(text, "index:", 6) == 0) {
        t->kind = TERM_INDEX, t->list = s + 6, t->list_end = end;
        if (index_list_ok(t->list, end)) return index_ranges_upward(t->list, end, m);
        goto bad;
    }
    if (strncmp(text, "nearest:", 8) == 0) {
        t->kind = TERM_NEAREST;
        if (numbers(text + 8, 3, t->point) == 0) return FBF_OK;
        goto bad;
    }
    if (axis_of(text[0]) >= 0 && (text[1] == '<' || text[1] == '>')) {
        t->axis = axis_of(text[0]);
        t->kind = text[1] == '<' ? TERM_LESS : TERM_GREATER;
        t->inclusive = text[2] == '=';
        if (number(text + 2 + t->inclusive, &t->value) == 0) return FBF_OK;
    }
bad:
    fbf__message(m.buf, m.size, "bad selection term '%.*s' (x<V, z>V, top[=F], bottom[=F], "
                 "index:I,J,K-L, nearest:X,Y,Z, all)", (int)(end - s), s);
    return FBF_E_INVALID_ARGUMENT;
}

/* The terms of spec into t (at most MAX_TERMS), *count of them; *axes from the suffix. */
static fbf_status parse(const char *spec, unsigned *axes, term *t, int *count, message m)
{
    unsigned suffix_axes = FBF_AXIS_ALL;
    const char *end = axes_suffix(spec, &suffix_axes), *s = spec;
    fbf_status st;
    *count = 0;
    if (end && !axes) {
        fbf__message(m.buf, m.size, "'%s': no axes suffix here", spec);
        return FBF_E_INVALID_ARGUMENT;
    }
    if (axes) *axes = suffix_axes;
    if (!end) end = spec + strlen(spec);
    if (s == end) {
        fbf__message(m.buf, m.size, "empty selection '%s'", spec);
        return FBF_E_INVALID_ARGUMENT;
    }
    /* every '&' is followed by a term: "z>0&" is refused as "z>0&&y<1" is (its empty term) */
    for (;;) {
        const char *amp = memchr(s, '&', (size_t)(end - s));
        const char *stop = amp ? amp : end;
        if (stop == s || (amp && amp + 1 == end)) {
            fbf__message(m.buf, m.size, "'%s': an empty term (around '&')", spec);
            return FBF_E_INVALID_ARGUMENT;
        }
        if (*count == MAX_TERMS) {
            fbf__message(m.buf, m.size, "'%s': at most %d terms", spec, MAX_TERMS);
            return FBF_E_INVALID_ARGUMENT;
        }
        if ((st = parse_term(s, stop, t + (*count)++, m)) != FBF_OK) return st;
        if (!amp) return FBF_OK;
        s = amp + 1;
    }
}

/* ---- applying -------------------------------------------------------------------------------- */

static void extent(int n, const double *xyz, int axis, double *lo, double *hi)
{
    int i;
    *lo = *hi = xyz[axis];
    for (i = 0; i < n; i++) *lo = fmin(*lo, xyz[3 * i + axis]), *hi = fmax(*hi, xyz[3 * i + axis]);
}

/* The first vertex of the least squared distance to p (the plain sums); *best that distance. */
static int nearest_plain(int n, const double *xyz, const double p[3], double *best)
{
    int i, k, at = 0;
    *best = INFINITY;
    for (i = 0; i < n; i++) {
        double d = 0;
        for (k = 0; k < 3; k++) {
            const double e = xyz[3 * (size_t)i + k] - p[k];
            d += e * e;
        }
        if (d < *best) *best = d, at = i;
    }
    return at;
}

/* A squared distance as s 4^e, s in [1, 12) (e = INT_MIN: the distance 0): no square under- or
 * overflows whatever the magnitudes (subnormal, or near DBL_MAX, where x - p is taken in
 * halves). */
typedef struct scaled_distance {
    int e;
    double s;
} scaled_distance;

static scaled_distance distance_scaled(const double *x, const double p[3])
{
    scaled_distance d = {INT_MIN, 0.0};
    double v[3], m = 0;
    int k, half = 0;
    for (k = 0; k < 3; k++) half |= !isfinite(v[k] = x[k] - p[k]);
    for (k = 0; k < 3 && half; k++) v[k] = 0.5 * x[k] - 0.5 * p[k];
    for (k = 0; k < 3; k++) m = fmax(m, fabs(v[k]));
    if (m == 0) return d;
    d.e = ilogb(m); /* m in [2^e, 2^(e+1)): each v / 2^e in (-2, 2) */
    for (k = 0; k < 3; k++) {
        const double t = ldexp(v[k], -d.e);
        d.s += t * t;
    }
    d.e += half;
    return d;
}

/* a < b: s in [1, 12), so exponents two apart decide alone (12 < 4^2). */
static int scaled_less(scaled_distance a, scaled_distance b)
{
    if (b.e == INT_MIN) return 0;
    if (a.e == INT_MIN) return 1;
    if (b.e - a.e >= 2 || a.e - b.e >= 2) return a.e < b.e;
    return a.e == b.e ? a.s < b.s : a.e < b.e ? a.s < 4 * b.s : 4 * a.s < b.s;
}

/* The first vertex of the least squared distance to p: the plain sums when their least is a
 * normal number (their rounding decides ties as it always has); when it overflows (a point or
 * positions beyond 1e154) or underflows (distances below 1e-154), the distances compared as
 * s 4^e, which neither can. */
static int nearest(int n, const double *xyz, const double p[3])
{
    double best;
    scaled_distance least;
    int i, at = nearest_plain(n, xyz, p, &best);
    if (best >= DBL_MIN && best < INFINITY) return at;
    least = distance_scaled(xyz, p), at = 0;
    for (i = 1; i < n; i++) {
        const scaled_distance d = distance_scaled(xyz + 3 * (size_t)i, p);
        if (scaled_less(d, least)) least = d, at = i;
    }
    return at;
}

/* The edge of the band of top=f (bottom=f): hi - f (hi - lo) (lo + f (hi - lo)). When the
 * extent overflows (positions beyond DBL_MAX / 2: hi - lo is infinite, and f = 0.05 would have
 * selected every vertex) the edge takes h = f (hi - lo) / 2 twice, hi - h - h: for f < 1 no
 * partial sum leaves [lo, hi]; an f >= 1 may reach -inf (+inf), every vertex, as it should. */
static double band_edge(double lo, double hi, double f, int top)
{
    const double extent = hi - lo, h = f * (0.5 * hi - 0.5 * lo);
    if (isfinite(extent)) return top ? hi - f * extent : lo + f * extent;
    return top ? (hi - h) - h : (lo + h) + h;
}

/* mark[i] &= "i is in the index list" (bit 1 marks the listed vertices for the while). */
static fbf_status apply_index(const term *t, int n, unsigned char *mark, message m)
{
    const char *s = t->list;
    int i;
    while (s < t->list_end) {
        char *e;
        long a = strtol(s, &e, 10), b = a;
        if (*e == '-' && e < t->list_end) b = strtol(e + 1, &e, 10);
        if (a < 0 || b >= n) { /* b >= a: index_ranges_upward */
            fbf__message(m.buf, m.size, "index %ld%s%.0ld out of range (the mesh has %d "
                         "vertices, 0 .. %d)", a, b != a ? "-" : "", b != a ? b : 0L, n, n - 1);
            return FBF_E_INVALID_ARGUMENT;
        }
        for (; a <= b; a++) mark[a] |= 2;
        s = e + 1;
    }
    for (i = 0; i < n; i++) mark[i] = (unsigned char)(mark[i] == 3);
    return FBF_OK;
}

static fbf_status apply_term(const term *t, int n, const double *xyz, int up,
                             unsigned char *mark, message m)
{
    double lo, hi;
    int i, at;
    switch (t->kind) {
    case TERM_INDEX: return apply_index(t, n, mark, m);
    case TERM_NEAREST:
        at = nearest(n, xyz, t->point);
        for (i = 0; i < n; i++) mark[i] &= i == at;
        return FBF_OK;
    case TERM_TOP: case TERM_BOTTOM: {
        double edge;
        extent(n, xyz, up, &lo, &hi);
        edge = band_edge(lo, hi, t->value, t->kind == TERM_TOP);
        for (i = 0; i < n; i++)
            mark[i] &= t->kind == TERM_TOP ? xyz[3 * i + up] >= edge : xyz[3 * i + up] <= edge;
        return FBF_OK;
    }
    case TERM_LESS: case TERM_GREATER:
        for (i = 0; i < n; i++) {
            const double v = xyz[3 * (size_t)i + (size_t)t->axis];
            mark[i] &= t->inclusive ? (t->kind == TERM_LESS ? v <= t->value : v >= t->value)
                                    : (t->kind == TERM_LESS ? v < t->value : v > t->value);
        }
        return FBF_OK;
    default: return FBF_OK; /* TERM_ALL */
    }
}

static fbf_status arguments_ok(const char *spec, int n, const double *xyz, int up,
                               const unsigned char *mark, message m)
{
    int i;
    if (!spec) {
        fbf__message(m.buf, m.size, "fbf_select_vertices: spec is NULL");
        return FBF_E_INVALID_ARGUMENT;
    }
    if (!xyz && !mark) return FBF_OK; /* the grammar alone */
    if (!xyz || !mark || n < 1 || n > INT_MAX / 3 || up < 0 || up > 2) {
        fbf__message(m.buf, m.size, "fbf_select_vertices: %s", !xyz || !mark
                     ? "positions and mark must both be given (or both NULL: the grammar alone)"
                     : n < 1 || n > INT_MAX / 3 ? "vertex_count must be in 1 .. INT_MAX / 3"
                     : "up_axis must be 0, 1 or 2");
        return FBF_E_INVALID_ARGUMENT;
    }
    for (i = 0; i < n; i++)
        if (!isfinite(xyz[3 * (size_t)i]) || !isfinite(xyz[3 * (size_t)i + 1]) ||
            !isfinite(xyz[3 * (size_t)i + 2])) {
            fbf__message(m.buf, m.size, "fbf_select_vertices: vertex %d is not finite", i);
            return FBF_E_NOT_FINITE;
        }
    return FBF_OK;
}

fbf_status fbf_select_vertices(const char *spec, int vertex_count, const double *positions,
                               int up_axis, unsigned char *mark, int *count, unsigned *axes,
                               char *error, size_t error_size)
{
    term terms[MAX_TERMS];
    message m;
    int term_count, i, k;
    fbf_status st;
    m.buf = error, m.size = error_size;
    if (error && error_size) error[0] = '\0';
    if (count) *count = 0;
    if ((st = arguments_ok(spec, vertex_count, positions, up_axis, mark, m)) != FBF_OK) return st;
    st = parse(spec, axes, terms, &term_count, m);
    if (!positions) return st;
    memset(mark, st == FBF_OK, (size_t)vertex_count);
    if (st != FBF_OK) return st;
    for (k = 0; k < term_count; k++)
        if ((st = apply_term(terms + k, vertex_count, positions, up_axis, mark, m)) != FBF_OK) {
            memset(mark, 0, (size_t)vertex_count);
            return st;
        }
    if (count)
        for (i = 0; i < vertex_count; i++) *count += mark[i];
    return FBF_OK;
}
