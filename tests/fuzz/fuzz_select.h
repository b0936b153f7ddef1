/* The checks of fbf_select_vertices that both targets make (fuzz_api's call 25 on a body's
 * positions, fuzz_obj's "#sel " lines on a loaded mesh's): the grammar's structure as README
 * states it, written here without src/select.c. Header-only (static), after fuzz_common.h. */
#ifndef FBF_FUZZ_SELECT_H
#define FBF_FUZZ_SELECT_H

#include "fuzz_common.h"

/* The text before a ":xyz" suffix (the part after the last ':' when it is only x, y and z),
 * as README's grammar has it: *suffix 1 when there is one. Written here from the grammar, not
 * from src/select.c. */
static size_t without_suffix(const char *spec, int *suffix)
{
    const char *colon = strrchr(spec, ':');
    size_t k;
    *suffix = 0;
    if (!colon || !colon[1]) return strlen(spec);
    for (k = 1; colon[k]; k++)
        if (colon[k] != 'x' && colon[k] != 'y' && colon[k] != 'z') return strlen(spec);
    *suffix = 1;
    return (size_t)(colon - spec);
}

/* fbf_select_vertices into a mark of exactly n bytes (so ASan sees a write past it) and a
 * message buffer of size bytes followed by a canary. */
static fbf_status select_into(const char *spec, int n, const double *xyz, int up,
                              unsigned char *mark, int *count, unsigned *axes, size_t size,
                              char *msg)
{
    char buf[FBF_ERROR_SIZE + 16];
    fbf_status st;
    memset(buf, 0x7f, sizeof buf);
    st = fbf_select_vertices(spec, n, xyz, up, mark, count, axes, size ? buf : NULL, size);
    FUZZ_CHECK(fuzz_known_status(st), "select('%s') returned the unknown status %d", spec,
               (int)st);
    if (size) {
        FUZZ_CHECK(memchr(buf, '\0', size) != NULL, "select('%s'): the message is not "
                   "terminated within its %lu bytes", spec, (unsigned long)size);
        FUZZ_CHECK(buf[size] == 0x7f, "select('%s') wrote past its %lu-byte message", spec,
                   (unsigned long)size);
    }
    if (msg) snprintf(msg, FBF_ERROR_SIZE, "%s", size ? buf : "");
    return st;
}

/* The vertex nearest p, to the rounding of a long double sum: the least distance, and whether
 * vertex at is within a relative 1e-12 of it. */
static int is_nearest(const double *xyz, int n, const double p[3], int at)
{
    long double best = -1.0L, d_at = 0.0L;
    int i, k;
    for (i = 0; i < n; i++) {
        long double d = 0.0L;
        for (k = 0; k < 3; k++) {
            const long double e = (long double)xyz[3 * i + k] - (long double)p[k];
            d += e * e;
        }
        if (best < 0.0L || d < best) best = d;
        if (i == at) d_at = d;
    }
    return d_at <= best * (1.0L + 1e-12L);
}

/* The single-term checks the harness can make without parsing numbers: all, top, bottom (the
 * extreme vertex is in; with no fraction given 0.05 > 0, so all of the extreme's equals too),
 * nearest (one vertex, the nearest). term: the term's text. */
static void check_term(const char *term, const double *xyz, int n, int up,
                       const unsigned char *mark, int count)
{
    int i, lo = 0, hi = 0;
    for (i = 1; i < n; i++) {
        if (xyz[3 * i + up] < xyz[3 * lo + up]) lo = i;
        if (xyz[3 * i + up] > xyz[3 * hi + up]) hi = i;
    }
    if (strcmp(term, "all") == 0) FUZZ_CHECK(count == n, "select('all') gave %d of %d", count, n);
    if (strncmp(term, "top", 3) == 0 || strncmp(term, "bottom", 6) == 0) {
        /* in the band of the fraction F of the extent (in long double: no overflow), to a
           rounding of the band's edge */
        const int top = term[0] == 't';
        const char *eq = strchr(term, '=');
        const long double f = eq ? strtod(eq + 1, NULL) : 0.05, a = xyz[3 * lo + up],
                          z = xyz[3 * hi + up];
        const long double edge = top ? z - f * (z - a) : a + f * (z - a);
        const long double tol = 1e-13L * (fabsl(a) + fabsl(z)) * (1.0L + f);
        FUZZ_CHECK(mark[top ? hi : lo], "select('%s') left out the %s vertex %d", term,
                   top ? "highest" : "lowest", top ? hi : lo);
        for (i = 0; i < n; i++) {
            const long double x = xyz[3 * i + up];
            const int in = top ? x >= edge + tol : x <= edge - tol;
            const int out = top ? x < edge - tol : x > edge + tol;
            FUZZ_CHECK(!(in && !mark[i]) && !(out && mark[i]),
                       "select('%s'): vertex %d at %.17g is %s, the band's edge is %.17Lg", term,
                       i, xyz[3 * i + up], mark[i] ? "in" : "out", edge);
        }
    }
    if (strncmp(term, "nearest:", 8) == 0) {
        double p[3];
        char *e;
        int at = -1;
        FUZZ_CHECK(count == 1, "select('%s') gave %d vertices", term, count);
        for (i = 0; i < n; i++)
            if (mark[i]) at = i;
        /* the point, read as the grammar says (strtod) */
        p[0] = strtod(term + 8, &e);
        p[1] = strtod(e + 1, &e);
        p[2] = strtod(e + 1, &e);
        FUZZ_CHECK(is_nearest(xyz, n, p, at), "select('%s') gave vertex %d, not the nearest",
                   term, at);
    }
}

/* The terms of a successful spec one by one (split at '&', the suffix left out): each alone
 * must succeed, and the spec's marks are their conjunction. */
static void check_conjunction(const char *spec, int n, const double *xyz, int up,
                              const unsigned char *mark)
{
    unsigned char *all = malloc((size_t)n), *one = malloc((size_t)n);
    char text[128], msg[FBF_ERROR_SIZE];
    int suffix, i, c;
    const size_t len = without_suffix(spec, &suffix);
    size_t start = 0;
    FUZZ_CHECK(all && one, "out of memory");
    memset(all, 1, (size_t)n);
    FUZZ_CHECK(len < sizeof text, "select('%s') succeeded with a term text of %lu", spec,
               (unsigned long)len);
    while (start <= len) {
        const char *amp = memchr(spec + start, '&', len - start);
        const size_t stop = amp ? (size_t)(amp - spec) : len;
        fbf_status st;
        memcpy(text, spec + start, stop - start);
        text[stop - start] = '\0';
        st = select_into(text, n, xyz, up, one, &c, NULL, sizeof msg, msg);
        FUZZ_CHECK(st == FBF_OK, "select('%s') succeeded but its term '%s' alone gave %s (%s)",
                   spec, text, fbf_status_string(st), msg);
        check_term(text, xyz, n, up, one, c);
        for (i = 0; i < n; i++) all[i] = (unsigned char)(all[i] && one[i]);
        start = stop + 1;
    }
    for (i = 0; i < n; i++)
        FUZZ_CHECK(all[i] == mark[i], "select('%s'): vertex %d is %d, its terms give %d", spec,
                   i, mark[i], all[i]);
    free(all);
    free(one);
}

/* Every promise a call on these positions can be checked against: a known status; a failure
 * with a message, no mark and count 0; a success with marks of 0 and 1, count their number,
 * axes 1..7 (all without a suffix) and the marks of its terms' conjunction; the grammar alone
 * (positions and mark NULL) gives the same status, but for an index out of range. */
static void check_selection(const char *spec, int n, const double *xyz, int up)
{
    unsigned char *mark = malloc(n > 0 ? (size_t)n : 1u);
    char msg[FBF_ERROR_SIZE];
    unsigned axes = 99u, axes_g = 98u;
    int count = -7, sum = 0, suffix, i;
    fbf_status st, grammar;
    FUZZ_CHECK(mark != NULL, "out of memory");
    memset(mark, 0x55, (size_t)n);
    st = select_into(spec, n, xyz, up, mark, &count, &axes, sizeof msg, msg);
    if (n < 1 || !xyz) { /* a mesh without vertices (fuzz_obj): refused, whatever the spec */
        FUZZ_CHECK(st == FBF_E_INVALID_ARGUMENT, "select('%s') of %d vertices: %s", spec, n,
                   fbf_status_string(st));
        free(mark);
        return;
    }
    grammar = select_into(spec, 0, NULL, 0, NULL, NULL, &axes_g, 0, NULL);
    (void)without_suffix(spec, &suffix);
    FUZZ_CHECK(st == FBF_OK ? msg[0] == '\0' : msg[0] != '\0', "select('%s'): %s, message '%s'",
               spec, fbf_status_string(st), msg);
    if (grammar != FBF_OK) FUZZ_CHECK(st == grammar, "select('%s'): %s, its grammar %s", spec,
                                      fbf_status_string(st), fbf_status_string(grammar));
    else if (st != FBF_OK)
        FUZZ_CHECK(st == FBF_E_INVALID_ARGUMENT && strstr(msg, "out of range") != NULL,
                   "select('%s'): the grammar is OK, the call %s (%s)", spec,
                   fbf_status_string(st), msg);
    for (i = 0; i < n; i++) {
        FUZZ_CHECK(mark[i] <= 1u && (st == FBF_OK || mark[i] == 0),
                   "select('%s') (%s): mark[%d] = %u", spec, fbf_status_string(st), i, mark[i]);
        sum += mark[i];
    }
    if (st == FBF_OK) {
        FUZZ_CHECK(count == sum, "select('%s'): count %d, %d marks", spec, count, sum);
        FUZZ_CHECK(axes >= 1u && axes <= 7u && (suffix || axes == FBF_AXIS_ALL) && axes == axes_g,
                   "select('%s'): axes %u (grammar alone %u)", spec, axes, axes_g);
        check_conjunction(spec, n, xyz, up, mark);
    } else {
        FUZZ_CHECK(count == 0, "a failed select('%s') set count %d", spec, count);
    }
    free(mark);
}

#endif
