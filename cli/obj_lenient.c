/* A lenient OBJ reader for `fiberfluid check` (and `repair`) when fbf_mesh_load_obj refuses a
 * file: the same `v` and `f` lines, the same corner forms and fans, but no validation beyond
 * parsing, so that fbf_mesh_check can count every problem (non-finite vertices, indices out of
 * range) instead of only the loader's first. It keeps the loader's limits (FBF_OBJ_MAX_LINE,
 * _VERTICES, _TRIANGLES, _BYTES), so that a file the loader refused for one is refused again
 * in bounded memory. */
#include "cli.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct lenient {
    double *pos;
    int *tri;
    size_t nv, nt, pos_cap, tri_cap;
} lenient;

static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f' || c == '\n';
}

static char *next_token(char **s)
{
    char *start = *s, *end;
    while (is_blank(*start)) start++;
    if (*start == '\0') return NULL;
    end = start;
    while (*end && !is_blank(*end)) end++;
    *s = *end ? end + 1 : end;
    *end = '\0';
    return start;
}

static int grow(void **data, size_t *cap, size_t used, size_t item)
{
    void *bigger;
    size_t want;
    if (used < *cap) return 0;
    want = *cap ? 2 * *cap : 64;
    if (want > (size_t)INT_MAX / 3) return -1;
    if (!(bigger = realloc(*data, want * item))) return -1;
    *data = bigger, *cap = want;
    return 0;
}

/* "a", "a/b", "a//c", "a/b/c": the vertex part as a long; -1 when the token is not a corner. */
static int corner(const char *tok, long *raw)
{
    const char *p = tok;
    char *end;
    *raw = strtol(p, &end, 10); /* saturates at LONG_MIN / LONG_MAX: out of range anyway */
    if (end == p) return -1;
    p = end;
    if (*p == '\0') return 0;
    if (*p++ != '/') return -1;
    if (*p != '/') {
        if ((void)strtol(p, &end, 10), end == p) return -1;
        p = end;
        if (*p == '\0') return 0;
        if (*p++ != '/') return -1;
    } else {
        p++;
    }
    if ((void)strtol(p, &end, 10), end == p) return -1;
    return *end == '\0' ? 0 : -1;
}

/* OBJ index (1-based, negative relative) to 0-based, as the loader does, kept when out of range
 * (clamped into an int: 0 becomes -1, anything beyond int stays beyond the vertices). */
static int index_of(long raw, size_t nv)
{
    long idx = raw > 0 ? raw - 1 : raw == 0 ? -1 : (long)nv + raw;
    if (idx < -1) idx = -1;
    if (idx > INT_MAX - 1) idx = INT_MAX - 1;
    return (int)idx;
}

static int add_triangle(lenient *m, int a, int b, int c)
{
    int *t;
    if (m->nt >= (size_t)FBF_OBJ_MAX_TRIANGLES) return -1;
    if (grow((void **)&m->tri, &m->tri_cap, m->nt, 3 * sizeof(int))) return -1;
    t = m->tri + 3 * m->nt++;
    t[0] = a, t[1] = b, t[2] = c;
    return 0;
}

static int parse_line(lenient *m, char *line, cli_lenient_info *info, const char **why)
{
    char *rest = line, *keyword, *tok, *comment = strchr(line, '#');
    if (comment) *comment = '\0';
    if (!(keyword = next_token(&rest))) return 0;
    if (!strcmp(keyword, "v")) {
        double xyz[3];
        int k;
        for (k = 0; k < 3; k++) {
            char *end;
            if (!(tok = next_token(&rest))) return *why = "a vertex needs 3 coordinates", -1;
            xyz[k] = strtod(tok, &end); /* nan and inf parse: fbf_mesh_check counts them */
            if (end == tok || *end) return *why = "bad vertex coordinate", -1;
        }
        if (m->nv >= (size_t)FBF_OBJ_MAX_VERTICES)
            return *why = "more vertices than FBF_OBJ_MAX_VERTICES", -1;
        if (grow((void **)&m->pos, &m->pos_cap, m->nv, 3 * sizeof(double)))
            return *why = "out of memory", -1;
        memcpy(m->pos + 3 * m->nv++, xyz, sizeof xyz);
    } else if (!strcmp(keyword, "f")) {
        int first = 0, prev = 0, cur, corners = 0;
        long raw;
        while ((tok = next_token(&rest))) {
            if (corner(tok, &raw)) return *why = "bad face vertex", -1;
            if (raw == 0) info->zero_indices++;
            cur = index_of(raw, m->nv);
            if (corners == 0) first = cur;
            if (corners >= 2 && add_triangle(m, first, prev, cur))
                return *why = m->nt >= (size_t)FBF_OBJ_MAX_TRIANGLES
                                  ? "more triangles than FBF_OBJ_MAX_TRIANGLES"
                                  : "out of memory",
                       -1;
            prev = cur;
            corners++;
        }
        if (corners < 3) info->short_faces++;
    }
    return 0;
}

/* The next line into *line (NUL-terminated, *cap bytes, realloc'ed), *bytes counting the bytes
 * read: 1 a line, 0 the end of the file, -1 with *why (NUL byte, out of memory, a limit). */
static int read_line(FILE *in, char **line, size_t *cap, long long *bytes, const char **why)
{
    size_t len = 0;
    int c;
    while ((c = fgetc(in)) != EOF) {
        if (++*bytes > FBF_OBJ_MAX_BYTES)
            return *why = "the file is longer than FBF_OBJ_MAX_BYTES", -1;
        if (c == '\n') break;
        if (c == '\0') return *why = "NUL byte in the line (not a text file)", -1;
        if ((long long)len >= FBF_OBJ_MAX_LINE)
            return *why = "the line is longer than FBF_OBJ_MAX_LINE", -1;
        if (len + 1 >= *cap) {
            char *bigger = realloc(*line, *cap ? 2 * *cap : 256);
            if (!bigger) return *why = "out of memory", -1;
            *line = bigger, *cap = *cap ? 2 * *cap : 256;
        }
        (*line)[len++] = (char)c;
    }
    if (len == 0 && c == EOF) return 0;
    if (!*line && !(*line = malloc(*cap = 256))) return *why = "out of memory", -1;
    (*line)[len] = '\0';
    return 1;
}

int cli_obj_lenient(const char *path, fbf_mesh *out, cli_lenient_info *info, char *error,
                    size_t error_size)
{
    lenient m;
    FILE *in = fopen(path, "rb");
    char *line = NULL;
    size_t cap = 0;
    unsigned long long line_no = 0;
    long long bytes = 0;
    const char *why = NULL;
    int got, rc = 0;
    memset(out, 0, sizeof *out);
    memset(info, 0, sizeof *info);
    memset(&m, 0, sizeof m);
    if (!in) return snprintf(error, error_size, "cannot open '%s' for reading", path), -1;
    while (!rc) {
        line_no++;
        if ((got = read_line(in, &line, &cap, &bytes, &why)) <= 0) {
            rc = got;
            break;
        }
        rc = parse_line(&m, line, info, &why);
    }
    if (!rc && ferror(in)) why = "read error", rc = -1;
    if (!rc && m.nv == 0) line_no = 0, why = "no `v` line: not an OBJ mesh", rc = -1;
    fclose(in);
    free(line);
    if (rc) {
        if (line_no) snprintf(error, error_size, "'%s' line %llu: %s", path, line_no, why);
        else snprintf(error, error_size, "'%s': %s", path, why);
        free(m.pos), free(m.tri);
        return -1;
    }
    out->vertex_count = (int)m.nv, out->positions = m.pos;
    out->triangle_count = (int)m.nt, out->triangles = m.tri;
    return 0;
}
