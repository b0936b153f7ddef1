/* Wavefront OBJ reading and writing (fbf_mesh_load_obj, fbf_mesh_save_obj, fbf_mesh_free).
 *
 * The reader is a single pass over the file, read in blocks of READ_BLOCK bytes, one line at a
 * time, into a line buffer that grows as needed. `v` lines append a vertex, `f` lines append the
 * fan triangles of their polygon; every other statement is skipped. Negative indices are resolved
 * against the vertices read so far; positive ones may point forward and are checked against the
 * final vertex count at the end. Every allocation goes through the caller's allocator, and arrays
 * grow by allocating a larger block, copying and freeing the old one (there is no realloc).
 * The limits (fbf__obj_limits: the line's length, the vertices, the triangles, the bytes read)
 * bound the memory and the time of a file that never ends: each is checked before what it
 * limits grows. */
#include "mesh_obj.h"

#include "common.h"

#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LINE_CAP0 256
#define VERTEX_CAP0 64
#define TRIANGLE_CAP0 64
#define READ_BLOCK 65536 /* bytes read from the file at a time */

typedef struct obj_reader {
    fbf_allocator al;
    fbf__obj_limits limits;
    FILE *file;
    const char *path;
    unsigned char *block; /* READ_BLOCK bytes: block[at..end) not yet taken */
    size_t at, end;
    long long bytes;     /* bytes taken from the file so far */
    char *line;          /* current line, NUL-terminated, without its line ending */
    size_t line_cap;
    unsigned long long line_no; /* 1-based number of the current line */
    int has_nul;         /* the current line holds a NUL byte */

    double *pos;
    size_t pos_cap;      /* in vertices */
    int nv;
    int *tri;
    size_t tri_cap;      /* in triangles */
    int nt;

    long max_index;      /* largest 0-based vertex index used by a face, -1 for none */
    unsigned long long max_index_line; /* first line that used it */

    char *error;
    size_t error_size;
} obj_reader;

/* Replaces *data (capacity *cap elements of elem bytes, used elements first) by a block with room
 * for at least need elements. */
static fbf_status grow(const fbf_allocator *al, void **data, size_t *cap, size_t used,
                       size_t need, size_t elem, size_t cap0)
{
    size_t new_cap = *cap ? *cap : cap0;
    void *block;
    if (need <= *cap) return FBF_OK;
    while (new_cap < need) {
        if (new_cap > SIZE_MAX / 2) return FBF_E_NOMEM;
        new_cap *= 2;
    }
    block = fbf__calloc(al, new_cap, elem);
    if (!block) return FBF_E_NOMEM;
    if (used) memcpy(block, *data, used * elem);
    fbf__free(al, *data);
    *data = block;
    *cap = new_cap;
    return FBF_OK;
}

/* *n: how many bytes of the block may be taken now, refilling it when it is empty; 0 at the end
 * of the file or on a read error (ferror tells which). A byte past max_bytes: FBF_E_IO. */
static fbf_status available(obj_reader *r, size_t *n)
{
    if (r->at == r->end) {
        r->at = 0;
        r->end = fread(r->block, 1, READ_BLOCK, r->file);
    }
    *n = r->end - r->at;
    if (*n == 0) return FBF_OK;
    if (r->bytes >= r->limits.max_bytes) {
        fbf__message(r->error, r->error_size, "'%s': line %llu: the file is longer than %lld "
                     "bytes (FBF_OBJ_MAX_BYTES; one that never ends?)", r->path, r->line_no + 1,
                     r->limits.max_bytes);
        return FBF_E_IO;
    }
    if ((long long)*n > r->limits.max_bytes - r->bytes)
        *n = (size_t)(r->limits.max_bytes - r->bytes);
    return FBF_OK;
}

static void take(obj_reader *r, size_t n)
{
    r->at += n;
    r->bytes += (long long)n;
}

/* Appends the n bytes at p to the current line of len bytes (within max_line). */
static fbf_status append(obj_reader *r, const unsigned char *p, size_t n, size_t *len)
{
    fbf_status st;
    if ((long long)n > r->limits.max_line - (long long)*len) {
        fbf__message(r->error, r->error_size, "'%s': line %llu is longer than %lld bytes "
                     "(FBF_OBJ_MAX_LINE; not an OBJ file?)", r->path, r->line_no + 1,
                     r->limits.max_line);
        return FBF_E_IO;
    }
    st = grow(&r->al, (void **)&r->line, &r->line_cap, *len, *len + n + 1, 1, LINE_CAP0);
    if (st != FBF_OK) return st;
    if (memchr(p, '\0', n)) r->has_nul = 1;
    memcpy(r->line + *len, p, n);
    *len += n;
    return FBF_OK;
}

/* Reads the next line into r->line. *got is 0 at the end of the file. A line ends at "\n",
 * "\r\n", a lone "\r" or the end of the file. The bytes up to the line's end are copied a run
 * at a time. */
static fbf_status read_line(obj_reader *r, int *got)
{
    size_t len = 0, n, k;
    int ended = 0;
    fbf_status st;
    *got = 0;
    r->has_nul = 0;
    st = grow(&r->al, (void **)&r->line, &r->line_cap, 0, 1, 1, LINE_CAP0);
    while (st == FBF_OK && !ended && (st = available(r, &n)) == FBF_OK && n > 0) {
        const unsigned char *p = r->block + r->at;
        for (k = 0; k < n && p[k] != '\n' && p[k] != '\r'; k++) continue;
        if ((st = append(r, p, k, &len)) != FBF_OK) break;
        take(r, k);
        if (k == n) continue;
        ended = 1;
        take(r, 1);
        if (p[k] == '\r' && (st = available(r, &n)) == FBF_OK && n > 0 &&
            r->block[r->at] == '\n')
            take(r, 1);
    }
    if (st != FBF_OK) return st;
    if (ferror(r->file)) {
        fbf__message(r->error, r->error_size, "'%s': read error at line %llu", r->path,
                     r->line_no + 1);
        return FBF_E_IO;
    }
    r->line[len] = '\0';
    if (!ended && len == 0) return FBF_OK; /* nothing after the last line ending */
    r->line_no++;
    *got = 1;
    return FBF_OK;
}

static int is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

static char *skip_blanks(char *s)
{
    while (is_blank(*s)) s++;
    return s;
}

/* Cuts the next whitespace-separated token out of *s (NUL-terminating it), or returns NULL. */
static char *next_token(char **s)
{
    char *start = skip_blanks(*s), *end = start;
    if (*start == '\0') return NULL;
    while (*end && !is_blank(*end)) end++;
    *s = *end ? end + 1 : end;
    *end = '\0';
    return start;
}

/* Puts "line N: what 'token'" into the error buffer and returns st. */
static fbf_status fail(obj_reader *r, fbf_status st, const char *what, const char *token)
{
    if (token)
        fbf__message(r->error, r->error_size, "line %llu: %s '%.40s'", r->line_no, what, token);
    else
        fbf__message(r->error, r->error_size, "line %llu: %s", r->line_no, what);
    return st;
}

static fbf_status parse_vertex(obj_reader *r, char *rest)
{
    double xyz[3];
    int k;
    fbf_status st;
    for (k = 0; k < 3; k++) {
        char *tok = next_token(&rest), *end;
        if (!tok) return fail(r, FBF_E_IO, "a vertex needs 3 coordinates", NULL);
        xyz[k] = strtod(tok, &end);
        if (end == tok || *end != '\0') return fail(r, FBF_E_IO, "bad vertex coordinate", tok);
        if (!fbf__is_finite(xyz[k]))
            return fail(r, FBF_E_NOT_FINITE, "vertex coordinate is not finite", tok);
    }
    /* Anything after z (w, or the colors some exporters add) is ignored. */
    if (r->nv >= r->limits.max_vertices) {
        fbf__message(r->error, r->error_size, "'%s': line %llu: more than %lld vertices "
                     "(FBF_OBJ_MAX_VERTICES)", r->path, r->line_no, r->limits.max_vertices);
        return FBF_E_IO;
    }
    if (r->nv >= INT_MAX / 3) /* 3 nv coordinates are indexed by int */
        return fail(r, FBF_E_INVALID_ARGUMENT, "more vertices than an int can index", NULL);
    st = grow(&r->al, (void **)&r->pos, &r->pos_cap, (size_t)r->nv, (size_t)r->nv + 1,
              3 * sizeof(double), VERTEX_CAP0);
    if (st != FBF_OK) return st;
    memcpy(r->pos + 3 * (size_t)r->nv, xyz, sizeof xyz);
    r->nv++;
    return FBF_OK;
}

/* Moves *s past an integer (optional sign, then digits); 0 when there is none. */
static int skip_integer(const char **s)
{
    const char *p = *s;
    if (*p == '-' || *p == '+') p++;
    if (*p < '0' || *p > '9') return 0;
    while (*p >= '0' && *p <= '9') p++;
    *s = p;
    return 1;
}

/* The texture and normal parts after the vertex index: "", "/b", "//c" or "/b/c". */
static int valid_corner_tail(const char *p)
{
    if (*p == '\0') return 1;                  /* a */
    if (*p++ != '/') return 0;
    if (*p == '/') {                            /* a//c */
        p++;
        return skip_integer(&p) && *p == '\0';
    }
    if (!skip_integer(&p)) return 0;            /* a/b */
    if (*p == '/') {                            /* a/b/c */
        p++;
        if (!skip_integer(&p)) return 0;
    }
    return *p == '\0';
}

/* One face corner "a", "a/b", "a//c" or "a/b/c" into a 0-based vertex index. */
static fbf_status parse_corner(obj_reader *r, const char *tok, int *index)
{
    const char *p = tok;
    long raw, idx;
    if (!skip_integer(&p) || !valid_corner_tail(p))
        return fail(r, FBF_E_IO, "bad face vertex", tok);
    raw = strtol(tok, NULL, 10); /* on overflow LONG_MIN or LONG_MAX: out of range below */
    if (raw == 0)
        return fail(r, FBF_E_IO, "face vertex index 0 (OBJ indices start at 1)", NULL);
    idx = raw > 0 ? raw - 1 : r->nv + raw;
    if (idx < 0 || idx >= INT_MAX) { /* the index as written (strtol saturates past long) */
        fbf__message(r->error, r->error_size,
                     "line %llu: face vertex index %.*s is out of range (%d vertices so far)",
                     r->line_no, (int)(p - tok), tok, r->nv);
        return FBF_E_BAD_MESH;
    }
    if (idx > r->max_index) {
        r->max_index = idx;
        r->max_index_line = r->line_no;
    }
    *index = (int)idx;
    return FBF_OK;
}

static fbf_status add_triangle(obj_reader *r, int a, int b, int c)
{
    fbf_status st;
    int *t;
    if (r->nt >= r->limits.max_triangles) {
        fbf__message(r->error, r->error_size, "'%s': line %llu: more than %lld triangles "
                     "(FBF_OBJ_MAX_TRIANGLES)", r->path, r->line_no, r->limits.max_triangles);
        return FBF_E_IO;
    }
    if (r->nt >= INT_MAX / 3) /* 3 nt indices are indexed by int */
        return fail(r, FBF_E_INVALID_ARGUMENT, "more triangles than an int can index", NULL);
    st = grow(&r->al, (void **)&r->tri, &r->tri_cap, (size_t)r->nt, (size_t)r->nt + 1,
              3 * sizeof(int), TRIANGLE_CAP0);
    if (st != FBF_OK) return st;
    t = r->tri + 3 * (size_t)r->nt++;
    t[0] = a;
    t[1] = b;
    t[2] = c;
    return FBF_OK;
}

/* A polygon v0 v1 ... vn-1 becomes the fan (v0, vi, vi+1). */
static fbf_status parse_face(obj_reader *r, char *rest)
{
    int first = 0, prev = 0, cur;
    size_t corners = 0;
    char *tok;
    fbf_status st;
    while ((tok = next_token(&rest)) != NULL) {
        if ((st = parse_corner(r, tok, &cur)) != FBF_OK) return st;
        if (corners == 0) first = cur;
        if (corners >= 2 && (st = add_triangle(r, first, prev, cur)) != FBF_OK) return st;
        prev = cur;
        corners++;
    }
    if (corners < 3) return fail(r, FBF_E_IO, "a face needs at least 3 vertices", NULL);
    return FBF_OK;
}

static fbf_status parse_line(obj_reader *r)
{
    char *rest, *comment, *keyword;
    if (r->has_nul) return fail(r, FBF_E_IO, "NUL byte in the line", NULL);
    comment = strchr(r->line, '#');
    if (comment) *comment = '\0';
    rest = r->line;
    keyword = next_token(&rest);
    if (!keyword) return FBF_OK;
    if (strcmp(keyword, "v") == 0) return parse_vertex(r, rest);
    if (strcmp(keyword, "f") == 0) return parse_face(r, rest);
    return FBF_OK; /* vn, vt, vp, usemtl, mtllib, o, g, s, l, ...: ignored */
}

static fbf_status parse_file(obj_reader *r)
{
    int got;
    fbf_status st;
    for (;;) {
        if ((st = read_line(r, &got)) != FBF_OK) return st;
        if (!got) break;
        if ((st = parse_line(r)) != FBF_OK) return st;
    }
    if (r->max_index >= r->nv) {
        fbf__message(r->error, r->error_size,
                     "line %llu: face vertex index %ld is out of range (the file has %d vertices)",
                     r->max_index_line, r->max_index + 1, r->nv);
        return FBF_E_BAD_MESH;
    }
    return FBF_OK;
}

fbf__obj_limits fbf__obj_default_limits(void)
{
    fbf__obj_limits l;
    l.max_line = FBF_OBJ_MAX_LINE;
    l.max_vertices = FBF_OBJ_MAX_VERTICES;
    l.max_triangles = FBF_OBJ_MAX_TRIANGLES;
    l.max_bytes = FBF_OBJ_MAX_BYTES;
    return l;
}

fbf_status fbf_mesh_load_obj(const char *path, const fbf_allocator *allocator, fbf_mesh *out,
                             char *error, size_t error_size)
{
    const fbf__obj_limits limits = fbf__obj_default_limits();
    return fbf__mesh_load_obj_limited(path, allocator, &limits, out, error, error_size);
}

fbf_status fbf__mesh_load_obj_limited(const char *path, const fbf_allocator *allocator,
                                      const fbf__obj_limits *limits, fbf_mesh *out, char *error,
                                      size_t error_size)
{
    obj_reader r;
    fbf_status st;
    if (error && error_size) error[0] = '\0';
    if (out) memset(out, 0, sizeof *out);
    if (!path || !out || !limits) {
        fbf__message(error, error_size, "fbf_mesh_load_obj: %s is NULL",
                     !path ? "path" : !out ? "out" : "limits");
        return FBF_E_INVALID_ARGUMENT;
    }
    memset(&r, 0, sizeof r);
    r.al = fbf__allocator_or_default(allocator);
    r.limits = *limits;
    r.max_index = -1;
    r.error = error;
    r.error_size = error_size;
    r.path = path;
    r.block = fbf__calloc(&r.al, READ_BLOCK, 1);
    if (!r.block) {
        fbf__message(error, error_size, "'%s': out of memory", path);
        return FBF_E_NOMEM;
    }
    r.file = fopen(path, "rb");
    if (!r.file) {
        fbf__free(&r.al, r.block);
        fbf__message(error, error_size, "cannot open '%s' for reading", path);
        return FBF_E_IO;
    }
    st = parse_file(&r);
    fclose(r.file);
    fbf__free(&r.al, r.block);
    fbf__free(&r.al, r.line);
    if (st == FBF_E_NOMEM) fbf__message(error, error_size, "'%s': out of memory", path);
    if (st != FBF_OK) {
        fbf__free(&r.al, r.pos);
        fbf__free(&r.al, r.tri);
        return st;
    }
    out->vertex_count = r.nv;
    out->positions = r.pos;
    out->triangle_count = r.nt;
    out->triangles = r.tri;
    out->allocator = r.al;
    return FBF_OK;
}

/* FBF_OK when the mesh can be written as it is. */
static fbf_status check_mesh(const fbf_mesh *m)
{
    size_t i, n;
    if (!m || m->vertex_count < 0 || m->triangle_count < 0) return FBF_E_INVALID_ARGUMENT;
    if ((m->vertex_count > 0 && !m->positions) || (m->triangle_count > 0 && !m->triangles))
        return FBF_E_INVALID_ARGUMENT;
    n = 3 * (size_t)m->triangle_count;
    for (i = 0; i < n; i++)
        if (m->triangles[i] < 0 || m->triangles[i] >= m->vertex_count)
            return FBF_E_INVALID_ARGUMENT;
    n = 3 * (size_t)m->vertex_count;
    for (i = 0; i < n; i++)
        if (!fbf__is_finite(m->positions[i])) return FBF_E_NOT_FINITE;
    return FBF_OK;
}

fbf_status fbf_mesh_save_obj(const char *path, const fbf_mesh *mesh)
{
    FILE *f;
    int i, bad = 0;
    fbf_status st;
    if (!path) return FBF_E_INVALID_ARGUMENT;
    if ((st = check_mesh(mesh)) != FBF_OK) return st;
    f = fopen(path, "w");
    if (!f) return FBF_E_IO;
    for (i = 0; i < mesh->vertex_count && !bad; i++) {
        const double *p = mesh->positions + 3 * (size_t)i;
        bad = fprintf(f, "v %.17g %.17g %.17g\n", p[0], p[1], p[2]) < 0;
    }
    for (i = 0; i < mesh->triangle_count && !bad; i++) {
        const int *t = mesh->triangles + 3 * (size_t)i;
        bad = fprintf(f, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1) < 0;
    }
    if (fflush(f) != 0 || ferror(f)) bad = 1;
    if (fclose(f) != 0) bad = 1;
    return bad ? FBF_E_IO : FBF_OK;
}

void fbf_mesh_free(fbf_mesh *mesh)
{
    if (!mesh) return;
    fbf__free(&mesh->allocator, mesh->positions);
    fbf__free(&mesh->allocator, mesh->triangles);
    memset(mesh, 0, sizeof *mesh);
}
