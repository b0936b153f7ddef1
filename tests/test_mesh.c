/* OBJ reading and writing, and the generators (octahedron, icosahedron, icosphere). */
#define _POSIX_C_SOURCE 200809L

#include "fiberfluid.h"
#include "helpers.h"
#include "mesh_obj.h"
#include "suites.h"

#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define PI 3.14159265358979323846

/* ---- helpers --------------------------------------------------------------------------------- */

/* A fresh empty file under /tmp; its name goes to buf (at least 32 bytes). */
static void temp_path(char *buf)
{
    int fd;
    strcpy(buf, "/tmp/fbf-mesh-XXXXXX");
    fd = mkstemp(buf);
    ck_assert_int_ge(fd, 0);
    close(fd);
}

static void write_bytes(const char *path, const char *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    ck_assert_ptr_nonnull(f);
    ck_assert_uint_eq(fwrite(data, 1, len, f), len);
    ck_assert_int_eq(fclose(f), 0);
}

/* Writes len bytes to a temporary file, loads it with allocator a (NULL: malloc) under the given
 * limits (NULL: fbf_mesh_load_obj, the header's), removes it. */
static fbf_status load_limited(const char *data, size_t len, const fbf_allocator *a,
                               const fbf__obj_limits *limits, fbf_mesh *m, char *err,
                               size_t err_size)
{
    char path[64];
    fbf_status st;
    temp_path(path);
    write_bytes(path, data, len);
    st = limits ? fbf__mesh_load_obj_limited(path, a, limits, m, err, err_size)
                : fbf_mesh_load_obj(path, a, m, err, err_size);
    remove(path);
    return st;
}

static fbf_status load_bytes_with(const char *data, size_t len, const fbf_allocator *a,
                                  fbf_mesh *m, char *err, size_t err_size)
{
    return load_limited(data, len, a, NULL, m, err, err_size);
}

static fbf_status load_text(const char *text, fbf_mesh *m, char *err, size_t err_size)
{
    return load_bytes_with(text, strlen(text), NULL, m, err, err_size);
}

static int is_zeroed(const fbf_mesh *m)
{
    fbf_mesh zero;
    memset(&zero, 0, sizeof zero);
    return memcmp(m, &zero, sizeof zero) == 0;
}

/* Fills *m with junk, so that a test sees whether a failing call zeroes it. */
static void dirty(fbf_mesh *m) { memset(m, 0xA5, sizeof *m); }

static void assert_triangles(const fbf_mesh *m, const int *expected, int count)
{
    int i, bad = -1;
    ck_assert_int_eq(m->triangle_count, count);
    for (i = 0; i < 3 * count && bad < 0; i++)
        if (m->triangles[i] != expected[i]) bad = i;
    if (bad < 0) return;
    ck_assert_msg(0, "triangles[%d] is %d, not %d", bad, m->triangles[bad], expected[bad]);
}

static double det3(const double *a, const double *b, const double *c)
{
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
}

static const double *vertex(const fbf_mesh *m, int t, int corner)
{
    return m->positions + 3 * m->triangles[3 * t + corner];
}

static double signed_volume(const fbf_mesh *m)
{
    double v = 0;
    int t;
    for (t = 0; t < m->triangle_count; t++)
        v += det3(vertex(m, t, 0), vertex(m, t, 1), vertex(m, t, 2));
    return v / 6;
}

static double triangle_area(const fbf_mesh *m, int t)
{
    const double *a = vertex(m, t, 0), *b = vertex(m, t, 1), *c = vertex(m, t, 2);
    double u[3], v[3], n[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    return 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

static double surface_area(const fbf_mesh *m)
{
    double s = 0;
    int t;
    for (t = 0; t < m->triangle_count; t++) s += triangle_area(m, t);
    return s;
}

typedef struct topology {
    int closed;          /* every undirected edge in exactly two triangles */
    int oriented;        /* no directed edge twice */
    long edges;          /* distinct undirected edges */
    long boundary_edges; /* undirected edges in one triangle */
    int used_vertices;   /* vertices some triangle uses */
} topology;

/* The half-edges (a, b) of the triangles, grouped by their smaller vertex lo (counting sort):
 * bucket lo holds the other vertex and whether the edge runs from lo. */
typedef struct half_edges {
    int *start; /* vertex_count + 1 offsets */
    int *other;
    char *from_lo;
} half_edges;

static half_edges group_half_edges(const fbf_mesh *m)
{
    int n = 3 * m->triangle_count, i;
    half_edges h;
    int *fill = calloc((size_t)m->vertex_count + 1, sizeof(int));
    h.start = calloc((size_t)m->vertex_count + 1, sizeof(int));
    h.other = malloc((size_t)n * sizeof(int) + 1);
    h.from_lo = malloc((size_t)n + 1);
    ck_assert(fill && h.start && h.other && h.from_lo);
    for (i = 0; i < n; i++) {
        int a = m->triangles[i], b = m->triangles[i % 3 == 2 ? i - 2 : i + 1];
        h.start[(a < b ? a : b) + 1]++;
    }
    for (i = 0; i < m->vertex_count; i++) h.start[i + 1] += h.start[i];
    for (i = 0; i < n; i++) {
        int a = m->triangles[i], b = m->triangles[i % 3 == 2 ? i - 2 : i + 1];
        int lo = a < b ? a : b, k = h.start[lo] + fill[lo]++;
        h.other[k] = a < b ? b : a;
        h.from_lo[k] = a < b;
    }
    free(fill);
    return h;
}

static topology analyse(const fbf_mesh *m)
{
    topology r;
    half_edges h = group_half_edges(m);
    int v, i, j;
    char *used = calloc((size_t)m->vertex_count + 1, 1);
    ck_assert_ptr_nonnull(used);
    r.closed = r.oriented = 1;
    r.edges = r.boundary_edges = 0;
    r.used_vertices = 0;
    for (i = 0; i < 3 * m->triangle_count; i++) used[m->triangles[i]] = 1;
    for (v = 0; v < m->vertex_count; v++) {
        r.used_vertices += used[v];
        for (i = h.start[v]; i < h.start[v + 1]; i++) {
            int uses = 0, first = 1;
            for (j = h.start[v]; j < h.start[v + 1]; j++) {
                if (h.other[j] != h.other[i]) continue;
                uses++;
                if (j < i) first = 0;
                if (j != i && h.from_lo[j] == h.from_lo[i]) r.oriented = 0;
            }
            if (!first) continue;
            r.edges++;
            if (uses == 1) r.boundary_edges++;
            if (uses != 2) r.closed = 0;
        }
    }
    free(h.start);
    free(h.other);
    free(h.from_lo);
    free(used);
    return r;
}

/* ---- the public meshes ----------------------------------------------------------------------- */

typedef struct mesh_facts {
    const char *file;
    int vertices, triangles, closed, euler, used_vertices;
    const char *volume; /* printed with 4 significant digits, as in the README */
    const char *size[3]; /* bounding box, likewise */
} mesh_facts;

static const mesh_facts public_meshes[] = {
    {"liver2.obj", 1170, 2336, 1, 2, 1170, "1.147", {"2.149", "1.175", "1.314"}},
    {"liver-smooth.obj", 2194, 4384, 1, 2, 2194, "39.27", {"6.386", "4.908", "4.412"}},
    {"cow.obj", 2903, 5804, 1, 1, 2903, "53.57", {"10.44", "6.397", "3.403"}},
    {"spot.obj", 2930, 5856, 1, 2, 2930, "0.7183", {"0.9431", "1.69", "1.718"}},
    {"stanford-bunny.obj", 35947, 69451, 0, 0, 35947 - 1113, "0.0007701",
     {"0.1557", "0.1543", "0.1207"}},
    {"fandisk.obj", 6475, 12946, 1, 2, 6475, "20.24", {"4.828", "5.245", "2.68"}},
    {"liver.obj", 181, 274, 1, 2, 139, "36.57", {"6.483", "4.939", "4.421"}},
    {"malleus.obj", 1876, 3748, 1, 2, 1876, "10.51", {"3.93", "3.028", "7.05"}},
    {"ball.obj", 242, 480, 1, 2, 242, "4.043", {"2", "2", "2"}},
};

static void assert_4_digits(double value, const char *expected, const char *file, const char *what)
{
    char got[64];
    snprintf(got, sizeof got, "%.4g", value);
    ck_assert_msg(strcmp(got, expected) == 0, "%s: %s is %s (%.9g), the README says %s", file,
                  what, got, value, expected);
}

START_TEST(test_public_mesh)
{
    const mesh_facts *f = &public_meshes[_i];
    char path[1024], err[256];
    fbf_mesh m;
    topology t;
    double lo[3], hi[3];
    int i, k, bad;
    fbf_status st = fbf_mesh_load_obj(test_mesh_path(f->file, path, sizeof path), NULL, &m, err,
                                      sizeof err);
    ck_assert_msg(st == FBF_OK, "%s: %s", path, err);
    ck_assert_str_eq(err, "");
    ck_assert_int_eq(m.vertex_count, f->vertices);
    ck_assert_int_eq(m.triangle_count, f->triangles);
    /* (Check's assertions are slow: loops count failures and assert once.) */
    for (i = 0, bad = 0; i < 3 * m.triangle_count; i++)
        bad += m.triangles[i] < 0 || m.triangles[i] >= m.vertex_count;
    ck_assert_int_eq(bad, 0);
    assert_4_digits(signed_volume(&m), f->volume, f->file, "the signed volume");
    for (k = 0; k < 3; k++) lo[k] = hi[k] = m.positions[k];
    for (i = 0; i < m.vertex_count; i++)
        for (k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], m.positions[3 * i + k]);
            hi[k] = fmax(hi[k], m.positions[3 * i + k]);
        }
    for (k = 0; k < 3; k++) assert_4_digits(hi[k] - lo[k], f->size[k], f->file, "a box side");
    t = analyse(&m);
    ck_assert_msg(t.closed == f->closed, "%s: closed is %d", f->file, t.closed);
    ck_assert_msg(t.oriented, "%s: not consistently oriented", f->file);
    ck_assert_int_eq(t.used_vertices, f->used_vertices);
    if (f->closed)
        ck_assert_int_eq(t.used_vertices - (int)t.edges + m.triangle_count, f->euler);
    else
        ck_assert_int_eq(t.boundary_edges, 223); /* the bunny's 5 holes */
    ck_assert(m.allocator.alloc != NULL && m.allocator.free != NULL);
    fbf_mesh_free(&m);
    ck_assert(is_zeroed(&m));
}
END_TEST

/* liver.obj has CRLF line endings: the last coordinate of each line must not carry the '\r'. */
START_TEST(test_liver_first_vertex)
{
    char path[1024];
    fbf_mesh m;
    ck_assert_int_eq(fbf_mesh_load_obj(test_mesh_path("liver.obj", path, sizeof path), NULL, &m,
                                       NULL, 0),
                     FBF_OK);
    ck_assert(m.positions[0] == -0.979259 && m.positions[1] == 2.23512 &&
              m.positions[2] == 2.61245);
    ck_assert_int_eq(m.triangles[0], 0);
    ck_assert_int_eq(m.triangles[1], 1);
    ck_assert_int_eq(m.triangles[2], 2);
    fbf_mesh_free(&m);
}
END_TEST

/* ---- small files ----------------------------------------------------------------------------- */

static const char four_vertices[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";

START_TEST(test_face_forms)
{
    static const char text[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                               "vt 0 0\nvt 1 0\nvn 0 0 1\n"
                               "f 1/1 2/2 3/1\n"
                               "f 1//1 3//1 4//1\n"
                               "f 1/2/1 4/1/1 2/2/1\n"
                               "f 4 3 2\n";
    static const int expected[] = {0, 1, 2, 0, 2, 3, 0, 3, 1, 3, 2, 1};
    fbf_mesh m;
    char err[128];
    ck_assert_int_eq(load_text(text, &m, err, sizeof err), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 4);
    ck_assert(m.positions[3] == 1 && m.positions[7] == 1 && m.positions[11] == 1);
    assert_triangles(&m, expected, 4);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_negative_indices)
{
    /* Relative indices count back from the last vertex read so far. */
    static const char text[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                               "v 0 0 1\nf -1 -2/1 -3//2\nf 1 -1 2\n";
    static const int expected[] = {0, 1, 2, 3, 2, 1, 0, 3, 1};
    fbf_mesh m;
    ck_assert_int_eq(load_text(text, &m, NULL, 0), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 4);
    assert_triangles(&m, expected, 3);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_polygons_fanned)
{
    static const char text[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
                               "f 1 2 3 4\n"
                               "f 5 1 2 3 4\n";
    static const int expected[] = {0, 1, 2, 0, 2, 3, 4, 0, 1, 4, 1, 2, 4, 2, 3};
    fbf_mesh m;
    ck_assert_int_eq(load_text(text, &m, NULL, 0), FBF_OK);
    assert_triangles(&m, expected, 5);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_comments_and_other_statements)
{
    static const char text[] = "# a comment\n"
                               "\n"
                               "   \t\n"
                               "mtllib x.mtl\no thing\ng group\ns off\nusemtl red\n"
                               "  v 1 2 3 # trailing comment\n"
                               "v\t4\t5\t6\t1.0\n"          /* w is ignored */
                               "v 7 8 9 0.5 0.25 0.125\n"   /* so are vertex colors */
                               "vp 0.5 0.5\nvn 1 0 0\nvt 0 1\n"
                               "l 1 2\n"
                               "#v 100 100 100\n"
                               "# f 1 2 3\n"
                               "f 1 2 3 # f 4 5 6\n"
                               "v 1e1 -2.5E-1 +0x1p2\n";
    fbf_mesh m;
    ck_assert_int_eq(load_text(text, &m, NULL, 0), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 4);
    ck_assert(m.positions[0] == 1 && m.positions[1] == 2 && m.positions[2] == 3);
    ck_assert(m.positions[3] == 4 && m.positions[4] == 5 && m.positions[5] == 6);
    ck_assert(m.positions[6] == 7 && m.positions[7] == 8 && m.positions[8] == 9);
    ck_assert(m.positions[9] == 10 && m.positions[10] == -0.25 && m.positions[11] == 4);
    ck_assert_int_eq(m.triangle_count, 1);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_line_endings)
{
    /* CRLF, a lone CR, and a last line without a line ending. */
    static const char crlf[] = "v 0 0 0\r\nv 1 0 0\r\n\r\nv 0 1 0\r\nv 0 0 1\r\nf 1 2 3\r\nf 1 3 4";
    static const char cr[] = "v 0 0 0\rv 1 0 0\rv 0 1 0\rv 0 0 1\rf 1 2 3\rf 1 3 4\r";
    static const int expected[] = {0, 1, 2, 0, 2, 3};
    fbf_mesh m;
    ck_assert_int_eq(load_text(crlf, &m, NULL, 0), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 4);
    ck_assert(m.positions[3] == 1 && m.positions[11] == 1);
    assert_triangles(&m, expected, 2);
    fbf_mesh_free(&m);
    ck_assert_int_eq(load_text(cr, &m, NULL, 0), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 4);
    assert_triangles(&m, expected, 2);
    fbf_mesh_free(&m);
    /* Line numbers count CRLF as one line ending. */
    {
        char err[128];
        ck_assert_int_eq(load_text("v 0 0 0\r\nv 1 0 0\r\n\r\nf 1 2\r\n", &m, err, sizeof err),
                         FBF_E_IO);
        ck_assert_ptr_nonnull(strstr(err, "line 4:"));
    }
}
END_TEST

START_TEST(test_unused_vertices_kept)
{
    static const char text[] = "v 0 0 0\nv 9 9 9\nv 1 0 0\nv 0 1 0\nf 1 3 4\nv 5 5 5\n";
    static const int expected[] = {0, 2, 3};
    fbf_mesh m;
    ck_assert_int_eq(load_text(text, &m, NULL, 0), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 5);
    ck_assert(m.positions[3] == 9 && m.positions[12] == 5);
    assert_triangles(&m, expected, 1);
    fbf_mesh_free(&m);
    /* A file with no faces, or nothing at all, is an empty mesh. */
    ck_assert_int_eq(load_text(four_vertices, &m, NULL, 0), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 4);
    ck_assert_int_eq(m.triangle_count, 0);
    fbf_mesh_free(&m);
    ck_assert_int_eq(load_text("", &m, NULL, 0), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 0);
    ck_assert_int_eq(m.triangle_count, 0);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_forward_reference)
{
    /* A positive index may name a vertex defined further down; it is checked at the end. */
    static const int expected[] = {0, 1, 2};
    fbf_mesh m;
    ck_assert_int_eq(load_text("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", &m, NULL, 0), FBF_OK);
    assert_triangles(&m, expected, 1);
    fbf_mesh_free(&m);
}
END_TEST

/* A line longer than FBF_OBJ_MAX_LINE is refused, naming it, in bounded memory; so is a file
 * of NUL bytes without an end (/dev/zero). */
START_TEST(test_line_too_long)
{
    const size_t len = (size_t)FBF_OBJ_MAX_LINE + 100;
    char *text = malloc(len + 16);
    FILE *zero;
    test_alloc state;
    fbf_allocator a;
    fbf_mesh m;
    char err[256];
    ck_assert_ptr_nonnull(text);
    memcpy(text, "v 0 0 0\n#", 10);
    memset(text + 10, 'x', len - 10);
    memset(&state, 0, sizeof state);
    a = test_allocator(&state);
    ck_assert_int_eq(load_bytes_with(text, len, &a, &m, err, sizeof err), FBF_E_IO);
    ck_assert_msg(strstr(err, "line 2 is longer than") != NULL, "message: %s", err);
    ck_assert_uint_le(state.peak_bytes, 4 * (size_t)FBF_OBJ_MAX_LINE);
    ck_assert_int_eq(state.live, 0);
    free(text);
    if ((zero = fopen("/dev/zero", "rb")) != NULL) {
        fclose(zero);
        ck_assert_int_eq(fbf_mesh_load_obj("/dev/zero", NULL, &m, err, sizeof err), FBF_E_IO);
        ck_assert_msg(strstr(err, "line 1 is longer than") != NULL, "message: %s", err);
    }
}
END_TEST

/* ---- limits: a file that never ends ----------------------------------------------------------- */

/* The limits the tests give the loader: small counts and bytes, so that an endless stream is
 * refused in a moment. */
static fbf__obj_limits small_limits(void)
{
    fbf__obj_limits l = fbf__obj_default_limits();
    l.max_vertices = 1000;
    l.max_triangles = 2000;
    l.max_bytes = 1 << 20;
    return l;
}

/* The public loader's limits are the header's, and the header's are the documented numbers. */
START_TEST(test_obj_limits_are_the_headers)
{
    const fbf__obj_limits l = fbf__obj_default_limits();
    ck_assert(l.max_line == FBF_OBJ_MAX_LINE && FBF_OBJ_MAX_LINE == 1048576L);
    ck_assert(l.max_vertices == FBF_OBJ_MAX_VERTICES && FBF_OBJ_MAX_VERTICES == 16777216L);
    ck_assert(l.max_triangles == FBF_OBJ_MAX_TRIANGLES && FBF_OBJ_MAX_TRIANGLES == 33554432L);
    ck_assert(l.max_bytes == FBF_OBJ_MAX_BYTES && FBF_OBJ_MAX_BYTES == 8589934592LL);
    /* 3 indices or coordinates an element stay within int at the limits */
    ck_assert(FBF_OBJ_MAX_TRIANGLES <= INT_MAX / 3 && FBF_OBJ_MAX_VERTICES <= INT_MAX / 3);
}
END_TEST

/* Each limit holds at its value and refuses one more, naming the limit and the line. */
START_TEST(test_obj_limits_exact)
{
    const fbf__obj_limits small = small_limits();
    fbf__obj_limits l = small;
    char *text = malloc(64 * 1024);
    size_t len = 0;
    fbf_mesh m;
    char err[FBF_ERROR_SIZE];
    int i;
    ck_assert_ptr_nonnull(text);
    for (i = 0; i < 1000; i++) len += (size_t)sprintf(text + len, "v %d 0 0\n", i);
    ck_assert_int_eq(load_limited(text, len, NULL, &l, &m, err, sizeof err), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 1000);
    fbf_mesh_free(&m);
    len += (size_t)sprintf(text + len, "v 0 0 0\n");
    dirty(&m);
    ck_assert_int_eq(load_limited(text, len, NULL, &l, &m, err, sizeof err), FBF_E_IO);
    ck_assert(is_zeroed(&m));
    ck_assert_msg(strstr(err, "line 1001: more than 1000 vertices (FBF_OBJ_MAX_VERTICES)") != NULL,
                  "message: %s", err);
    /* 2000 triangles (1000 quads) load, the quad that makes 2002 is refused at its line */
    len = (size_t)sprintf(text, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n");
    for (i = 0; i < 1000; i++) len += (size_t)sprintf(text + len, "f 1 2 3 4\n");
    ck_assert_int_eq(load_limited(text, len, NULL, &l, &m, err, sizeof err), FBF_OK);
    ck_assert_int_eq(m.triangle_count, 2000);
    fbf_mesh_free(&m);
    len += (size_t)sprintf(text + len, "f 1 2 3 4\n");
    ck_assert_int_eq(load_limited(text, len, NULL, &l, &m, err, sizeof err), FBF_E_IO);
    ck_assert_msg(strstr(err, "line 1005: more than 2000 triangles (FBF_OBJ_MAX_TRIANGLES)") != NULL,
                  "message: %s", err);
    /* a file of exactly max_bytes loads; one byte more is refused (the byte is on line 1004) */
    l.max_bytes = (long long)len;
    ck_assert_int_eq(load_limited(text, len - 10, NULL, &l, &m, err, sizeof err), FBF_OK);
    fbf_mesh_free(&m);
    l.max_bytes = (long long)len - 11;
    ck_assert_int_eq(load_limited(text, len - 10, NULL, &l, &m, err, sizeof err), FBF_E_IO);
    ck_assert_msg(strstr(err, "line 1004: the file is longer than") != NULL &&
                      strstr(err, "(FBF_OBJ_MAX_BYTES") != NULL, "message: %s", err);
    /* and a line of exactly max_line bytes loads, one byte more is refused */
    l = small;
    l.max_line = 7;
    strcpy(text, "v 1 2 3\r\nv 1 2 3");
    ck_assert_int_eq(load_limited(text, strlen(text), NULL, &l, &m, err, sizeof err), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 2);
    fbf_mesh_free(&m);
    strcpy(text, "v 1 2 3\nv 1 2 3 ");
    ck_assert_int_eq(load_limited(text, strlen(text), NULL, &l, &m, err, sizeof err), FBF_E_IO);
    ck_assert_msg(strstr(err, "line 2 is longer than 7 bytes (FBF_OBJ_MAX_LINE") != NULL,
                  "message: %s", err);
    free(text);
}
END_TEST

/* A child process that writes `line` into the FIFO at path forever: until the reader closes it
 * (SIGPIPE) or 15 s pass (alarm; a loader without limits then sees an end and succeeds, and
 * the test fails on the status). SIGALRM gets its default action back: the test runner's
 * handler, inherited, would kill the whole process group. */
static pid_t endless_writer(const char *path, const char *line)
{
    const pid_t pid = fork();
    ck_assert_int_ge(pid, 0);
    if (pid == 0) {
        char block[4096];
        const size_t n = strlen(line);
        size_t k = 0;
        int fd;
        signal(SIGPIPE, SIG_DFL);
        signal(SIGALRM, SIG_DFL);
        alarm(15);
        while (k + n <= sizeof block) memcpy(block + k, line, n), k += n;
        fd = open(path, O_WRONLY);
        while (fd >= 0 && write(fd, block, k) > 0) continue;
        _exit(0);
    }
    return pid;
}

static double seconds_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef struct endless_case {
    const char *line;           /* sent forever, each a valid OBJ line */
    const char *limit;          /* what the message must name */
    unsigned long long line_no; /* the line it must name; 0: the line of byte max_bytes + 1 */
} endless_case;

static const endless_case endless[] = {
    {"v 0 0 0\n", "more than 1000 vertices (FBF_OBJ_MAX_VERTICES)", 1001},
    {"f 1 2 3 4\n", "more than 2000 triangles (FBF_OBJ_MAX_TRIANGLES)", 1001},
    {"# a comment\n", "the file is longer than 1048576 bytes (FBF_OBJ_MAX_BYTES", 0},
    {"\n", "the file is longer than 1048576 bytes (FBF_OBJ_MAX_BYTES", 0},
    {"vn 0 0 1\r\n", "the file is longer than 1048576 bytes (FBF_OBJ_MAX_BYTES", 0},
};

/* A FIFO fed valid lines forever is refused with FBF_E_IO naming the limit and its line, in
 * bounded time and in less memory than the stream it read (the bytes limit: 1 MiB). */
START_TEST(test_endless_fifo)
{
    const endless_case *c = &endless[_i];
    const fbf__obj_limits l = small_limits();
    const unsigned long long n = strlen(c->line);
    const unsigned long long line = c->line_no ? c->line_no : (unsigned long long)l.max_bytes / n + 1;
    char dir[] = "/tmp/fbf-fifo-XXXXXX", path[64], err[FBF_ERROR_SIZE], expected[64];
    test_alloc state;
    fbf_allocator a;
    fbf_mesh m;
    fbf_status st;
    double t0, elapsed;
    pid_t writer;
    int status;
    ck_assert_ptr_nonnull(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/endless.obj", dir);
    ck_assert_int_eq(mkfifo(path, 0600), 0);
    writer = endless_writer(path, c->line);
    memset(&state, 0, sizeof state);
    a = test_allocator(&state);
    t0 = seconds_now();
    st = fbf__mesh_load_obj_limited(path, &a, &l, &m, err, sizeof err);
    elapsed = seconds_now() - t0;
    kill(writer, SIGKILL);
    ck_assert_int_eq(waitpid(writer, &status, 0), writer);
    unlink(path);
    rmdir(dir);
    ck_assert_msg(st == FBF_E_IO, "status %d (%s) after %g s for endless '%s'", st, err, elapsed,
                  c->line);
    ck_assert_msg(strstr(err, c->limit) != NULL, "message: %s", err);
    snprintf(expected, sizeof expected, "line %llu", line);
    ck_assert_msg(strstr(err, expected) != NULL, "message: %s (not %s)", err, expected);
    ck_assert(is_zeroed(&m));
    ck_assert_int_eq(state.live, 0);
    /* the read block (64 KiB), a line, 1024 positions and 2048 triangles while they grow */
    ck_assert_msg(state.peak_bytes < 256 * 1024, "peak %zu bytes", state.peak_bytes);
    ck_assert_msg(elapsed < 10.0, "took %g s", elapsed);
}
END_TEST

/* Lines far longer than any buffer: a padded vertex, a long comment, a 5000-gon. */
START_TEST(test_long_lines)
{
    const int n = 5000, pad = 300000;
    size_t cap = (size_t)pad * 2 + (size_t)n * 80 + 1000, len = 0;
    char *text = malloc(cap);
    fbf_mesh m;
    char err[128];
    int i, bad;
    ck_assert_ptr_nonnull(text);
    text[0] = '#';
    memset(text + 1, 'x', (size_t)pad);
    len = (size_t)pad + 1;
    text[len++] = '\n';
    len += (size_t)sprintf(text + len, "v");
    memset(text + len, ' ', (size_t)pad);
    len += (size_t)pad;
    len += (size_t)sprintf(text + len, "1.5 %*s 2.5 3.5\n", 1000, "");
    for (i = 1; i < n; i++) {
        double a = 2 * PI * i / n;
        len += (size_t)sprintf(text + len, "v %.17g %.17g 0\n", cos(a), sin(a));
    }
    text[len++] = 'f';
    for (i = 1; i <= n; i++) len += (size_t)sprintf(text + len, " %d//%d", i, i);
    ck_assert_uint_lt(len, cap);
    ck_assert_int_eq(load_bytes_with(text, len, NULL, &m, err, sizeof err), FBF_OK);
    ck_assert_int_eq(m.vertex_count, n);
    ck_assert(m.positions[0] == 1.5 && m.positions[1] == 2.5 && m.positions[2] == 3.5);
    ck_assert_int_eq(m.triangle_count, n - 2);
    for (i = 0, bad = 0; i < n - 2; i++)
        bad += m.triangles[3 * i] != 0 || m.triangles[3 * i + 1] != i + 1 ||
               m.triangles[3 * i + 2] != i + 2;
    ck_assert_int_eq(bad, 0);
    fbf_mesh_free(&m);
    /* A bad token at the end of a long face line is still found. */
    len += (size_t)sprintf(text + len, " 7x\n");
    ck_assert_int_eq(load_bytes_with(text, len, NULL, &m, err, sizeof err), FBF_E_IO);
    ck_assert_ptr_nonnull(strstr(err, "line 5002:"));
    ck_assert(is_zeroed(&m));
    free(text);
}
END_TEST

/* ---- errors ---------------------------------------------------------------------------------- */

/* Loads text, expects status and, when line > 0, "line <line>:" in the message. */
static void expect_error(const char *text, fbf_status status, int line)
{
    fbf_mesh m;
    char err[256], want[32];
    dirty(&m);
    ck_assert_msg(load_text(text, &m, err, sizeof err) == status, "'%s' gave '%s'", text, err);
    ck_assert_msg(is_zeroed(&m), "'%s' left the mesh dirty", text);
    ck_assert_msg(err[0] != '\0', "'%s' left no message", text);
    if (line > 0) {
        snprintf(want, sizeof want, "line %d:", line);
        ck_assert_msg(strstr(err, want) != NULL, "'%s': message '%s' lacks '%s'", text, err, want);
    }
}

START_TEST(test_missing_file)
{
    const char *path = "/tmp/fbf-mesh-no-such-dir/no-such-file.obj";
    fbf_mesh m;
    char err[256];
    dirty(&m);
    ck_assert_int_eq(fbf_mesh_load_obj(path, NULL, &m, err, sizeof err), FBF_E_IO);
    ck_assert(is_zeroed(&m));
    ck_assert_ptr_nonnull(strstr(err, path));
    /* A directory opens but cannot be read. */
    dirty(&m);
    ck_assert_int_eq(fbf_mesh_load_obj("/tmp", NULL, &m, err, sizeof err), FBF_E_IO);
    ck_assert(is_zeroed(&m));
    ck_assert_ptr_nonnull(strstr(err, "/tmp"));
    /* No message buffer, or a tiny one, is fine. */
    ck_assert_int_eq(fbf_mesh_load_obj(path, NULL, &m, NULL, 0), FBF_E_IO);
    strcpy(err, "xxxxxxxx");
    ck_assert_int_eq(fbf_mesh_load_obj(path, NULL, &m, err, 4), FBF_E_IO);
    ck_assert_uint_eq(strlen(err), 3);
    ck_assert_int_eq(err[5], 'x');
}
END_TEST

START_TEST(test_null_arguments)
{
    fbf_mesh m;
    char path[1024];
    ck_assert_int_eq(fbf_mesh_load_obj(NULL, NULL, &m, NULL, 0), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_load_obj(test_mesh_path("ball.obj", path, sizeof path), NULL, NULL,
                                       NULL, 0),
                     FBF_E_INVALID_ARGUMENT);
}
END_TEST

START_TEST(test_malformed_lines)
{
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", FBF_E_IO, 4);
    expect_error("v 0 0 0\nv 1 0 0\n# f 1 2\n\nf 1\n", FBF_E_IO, 5);
    expect_error("v 0 0 0\nf\n", FBF_E_IO, 2);
    expect_error("v 0 0 0\nv 1 2 x\n", FBF_E_IO, 2);
    expect_error("v 1 2\n", FBF_E_IO, 1);
    expect_error("v 1 2 # 3\n", FBF_E_IO, 1);
    expect_error("v\n", FBF_E_IO, 1);
    expect_error("v 1 2 3x\n", FBF_E_IO, 1);
    expect_error("v 1,5 2 3\n", FBF_E_IO, 1);
}
END_TEST

START_TEST(test_malformed_faces)
{
    char text[256];
    static const char *bad[] = {"1 2 0", "1 2 x", "1 2 3x", "1/ 2 3", "1/1/ 2 3", "1//1/1 2 3",
                                "1/x 2 3", "1//x 2 3", "/1 2 3", "1 2 - 3", "1 2 3 //", "1 2 3.0"};
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        snprintf(text, sizeof text, "%sf %s\n", four_vertices, bad[i]);
        expect_error(text, FBF_E_IO, 5);
    }
}
END_TEST

START_TEST(test_index_out_of_range)
{
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n", FBF_E_BAD_MESH, 5);
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\nf 1 2 3\n", FBF_E_BAD_MESH, 4);
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999999\n", FBF_E_BAD_MESH, 4);
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -99999999999999999999999\n", FBF_E_BAD_MESH,
                 4);
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2147483648\n", FBF_E_BAD_MESH, 4);
    /* A forward reference never satisfied: named at the line that used the index. */
    expect_error("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\nf 1 2 4\n", FBF_E_BAD_MESH, 5);
}
END_TEST

START_TEST(test_not_finite)
{
    expect_error("v 0 0 0\nv nan 0 0\n", FBF_E_NOT_FINITE, 2);
    expect_error("v 0 inf 0\n", FBF_E_NOT_FINITE, 1);
    expect_error("v 0 0 -Infinity\n", FBF_E_NOT_FINITE, 1);
    expect_error("v 1e999 0 0\n", FBF_E_NOT_FINITE, 1);
}
END_TEST

START_TEST(test_nul_byte)
{
    static const char text[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\0 4\n";
    fbf_mesh m;
    char err[128];
    dirty(&m);
    ck_assert_int_eq(load_bytes_with(text, sizeof text - 1, NULL, &m, err, sizeof err), FBF_E_IO);
    ck_assert(is_zeroed(&m));
    ck_assert_ptr_nonnull(strstr(err, "line 5:"));
}
END_TEST

/* ---- writing --------------------------------------------------------------------------------- */

static void assert_same_mesh(const fbf_mesh *a, const fbf_mesh *b)
{
    size_t position_bytes = 3 * sizeof(double) * (size_t)a->vertex_count;
    size_t triangle_bytes = 3 * sizeof(int) * (size_t)a->triangle_count;
    ck_assert_int_eq(a->vertex_count, b->vertex_count);
    ck_assert_int_eq(a->triangle_count, b->triangle_count);
    ck_assert(memcmp(a->positions, b->positions, position_bytes) == 0);
    ck_assert(memcmp(a->triangles, b->triangles, triangle_bytes) == 0);
}

static void round_trip(const fbf_mesh *a)
{
    char path[64], err[256];
    fbf_mesh b;
    temp_path(path);
    ck_assert_int_eq(fbf_mesh_save_obj(path, a), FBF_OK);
    ck_assert_int_eq(fbf_mesh_load_obj(path, NULL, &b, err, sizeof err), FBF_OK);
    remove(path);
    assert_same_mesh(a, &b);
    fbf_mesh_free(&b);
}

START_TEST(test_round_trip)
{
    fbf_mesh m;
    char path[1024];
    int i;
    /* Coordinates with all 17 digits (1/3 of a unit sphere), and extreme magnitudes. */
    ck_assert_int_eq(fbf_mesh_icosphere(3, 1.0 / 3, NULL, &m), FBF_OK);
    m.positions[0] = 1e-300;
    m.positions[1] = -4.9406564584124654e-324;
    m.positions[2] = 1.7976931348623157e308;
    m.positions[3] = -0.0;
    round_trip(&m);
    fbf_mesh_free(&m);
    ck_assert_int_eq(fbf_mesh_load_obj(test_mesh_path("spot.obj", path, sizeof path), NULL, &m,
                                       NULL, 0),
                     FBF_OK);
    for (i = 0; i < 3 * m.vertex_count; i++) m.positions[i] = m.positions[i] * PI + 1e-9;
    round_trip(&m);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_save_errors)
{
    fbf_mesh m;
    char path[64];
    FILE *full;
    temp_path(path);
    ck_assert_int_eq(fbf_mesh_save_obj(path, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_octahedron(1, NULL, &m), FBF_OK);
    ck_assert_int_eq(fbf_mesh_save_obj(NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_save_obj("/tmp/fbf-mesh-no-such-dir/x.obj", &m), FBF_E_IO);
    full = fopen("/dev/full", "w");
    if (full) { /* writes fail there with ENOSPC (Linux) */
        fclose(full);
        ck_assert_int_eq(fbf_mesh_save_obj("/dev/full", &m), FBF_E_IO);
    }
    m.triangles[5] = 6;
    ck_assert_int_eq(fbf_mesh_save_obj(path, &m), FBF_E_INVALID_ARGUMENT);
    m.triangles[5] = -1;
    ck_assert_int_eq(fbf_mesh_save_obj(path, &m), FBF_E_INVALID_ARGUMENT);
    m.triangles[5] = 4;
    m.positions[7] = NAN;
    ck_assert_int_eq(fbf_mesh_save_obj(path, &m), FBF_E_NOT_FINITE);
    m.positions[7] = 0;
    m.vertex_count = -1;
    ck_assert_int_eq(fbf_mesh_save_obj(path, &m), FBF_E_INVALID_ARGUMENT);
    m.vertex_count = 6;
    ck_assert_int_eq(fbf_mesh_save_obj(path, &m), FBF_OK);
    remove(path);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_free)
{
    fbf_mesh m;
    fbf_mesh_free(NULL);
    ck_assert_int_eq(fbf_mesh_icosahedron(1, NULL, &m), FBF_OK);
    fbf_mesh_free(&m);
    ck_assert(is_zeroed(&m));
    fbf_mesh_free(&m);
    ck_assert(is_zeroed(&m));
}
END_TEST

/* ---- generators ------------------------------------------------------------------------------ */

/* Every vertex at distance r, closed, consistently oriented, each face outward, Euler 2. */
static void assert_sphere_mesh(const fbf_mesh *m, double r)
{
    topology t = analyse(m);
    int i;
    double worst = 0;
    int inward = 0;
    for (i = 0; i < m->vertex_count; i++) {
        const double *p = m->positions + 3 * i;
        worst = fmax(worst, fabs(sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - r));
    }
    ck_assert_msg(worst <= 1e-12 * r, "a vertex is %.3g off the sphere of radius %g", worst, r);
    ck_assert(t.closed);
    ck_assert(t.oriented);
    ck_assert_int_eq(t.used_vertices, m->vertex_count);
    ck_assert_int_eq(m->vertex_count - (int)t.edges + m->triangle_count, 2);
    for (i = 0; i < m->triangle_count; i++)
        inward += !(det3(vertex(m, i, 0), vertex(m, i, 1), vertex(m, i, 2)) > 0);
    ck_assert_int_eq(inward, 0);
}

START_TEST(test_icosphere_counts)
{
    static const int vertices[] = {12, 42, 162, 642, 2562, 10242, 40962, 163842};
    double sphere = 4.0 / 3 * PI, previous = 0;
    int s;
    for (s = 0; s <= 7; s++) {
        fbf_mesh m;
        ck_assert_int_eq(fbf_mesh_icosphere(s, 1, NULL, &m), FBF_OK);
        ck_assert_int_eq(m.vertex_count, vertices[s]);
        ck_assert_int_eq(m.triangle_count, 20 << (2 * s));
        if (s <= 5) {
            double v = signed_volume(&m);
            assert_sphere_mesh(&m, 1);
            ck_assert_msg(v > previous && v < sphere, "level %d: volume %.17g", s, v);
            previous = v;
        }
        fbf_mesh_free(&m);
    }
    ck_assert_double_lt(sphere - previous, 2e-3 * sphere); /* 10242 vertices: within 0.2% */
}
END_TEST

START_TEST(test_icosphere_radius)
{
    fbf_mesh m, unit;
    int i;
    double worst = 0;
    ck_assert_int_eq(fbf_mesh_icosphere(3, 2.5, NULL, &m), FBF_OK);
    assert_sphere_mesh(&m, 2.5);
    ck_assert_int_eq(fbf_mesh_icosphere(3, 1, NULL, &unit), FBF_OK);
    ck_assert(memcmp(m.triangles, unit.triangles, 3 * (size_t)m.triangle_count * sizeof(int)) == 0);
    for (i = 0; i < 3 * m.vertex_count; i++)
        worst = fmax(worst, fabs(m.positions[i] - 2.5 * unit.positions[i]));
    ck_assert_double_le(worst, 1e-15);
    fbf_mesh_free(&m);
    fbf_mesh_free(&unit);
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1e-3, NULL, &m), FBF_OK);
    assert_sphere_mesh(&m, 1e-3);
    ck_assert_double_lt(fabs(signed_volume(&m) / (4.0 / 3 * PI * 1e-9) - 1), 0.05);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_icosphere_deterministic)
{
    fbf_mesh a, b, ico;
    ck_assert_int_eq(fbf_mesh_icosphere(4, 1.25, NULL, &a), FBF_OK);
    ck_assert_int_eq(fbf_mesh_icosphere(4, 1.25, NULL, &b), FBF_OK);
    assert_same_mesh(&a, &b);
    fbf_mesh_free(&a);
    fbf_mesh_free(&b);
    /* Level 0 is the icosahedron, and each level keeps the vertices of the one before. */
    ck_assert_int_eq(fbf_mesh_icosphere(0, 1.25, NULL, &a), FBF_OK);
    ck_assert_int_eq(fbf_mesh_icosahedron(1.25, NULL, &ico), FBF_OK);
    assert_same_mesh(&a, &ico);
    ck_assert_int_eq(fbf_mesh_icosphere(2, 1.25, NULL, &b), FBF_OK);
    ck_assert(memcmp(a.positions, b.positions, 12 * 3 * sizeof(double)) == 0);
    fbf_mesh_free(&a);
    fbf_mesh_free(&b);
    fbf_mesh_free(&ico);
}
END_TEST

/* Midpoints shared and pushed out at every level: edges stay close to the icosahedron's edge
 * halved once per level, and no triangle is a sliver. */
START_TEST(test_icosphere_edges_even)
{
    fbf_mesh m;
    double lo = 1e300, hi = 0;
    int t, k;
    ck_assert_int_eq(fbf_mesh_icosphere(4, 1, NULL, &m), FBF_OK);
    for (t = 0; t < m.triangle_count; t++)
        for (k = 0; k < 3; k++) {
            const double *a = vertex(&m, t, k), *b = vertex(&m, t, (k + 1) % 3);
            double d = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                            (a[2] - b[2]) * (a[2] - b[2]));
            lo = fmin(lo, d);
            hi = fmax(hi, d);
        }
    /* The icosahedron's edge 1.0515 halved 4 times is 0.0657; pushed out, 0.069 to 0.083. */
    ck_assert_double_gt(lo, 0.06);
    ck_assert_double_lt(hi, 0.09);
    ck_assert_double_lt(hi / lo, 1.25); /* measured 1.194 */
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_octahedron)
{
    fbf_mesh m;
    int i, k;
    ck_assert_int_eq(fbf_mesh_octahedron(1, NULL, &m), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 6);
    ck_assert_int_eq(m.triangle_count, 8);
    assert_sphere_mesh(&m, 1);
    ck_assert_double_eq_tol(surface_area(&m), 4 * sqrt(3.0), 1e-12);
    ck_assert_double_eq_tol(surface_area(&m), 6.92820, 1e-5);
    ck_assert_double_eq_tol(signed_volume(&m), 4.0 / 3, 1e-14);
    for (i = 0; i < 6; i++) { /* on the axes */
        int nonzero = 0;
        for (k = 0; k < 3; k++) nonzero += m.positions[3 * i + k] != 0;
        ck_assert_int_eq(nonzero, 1);
    }
    fbf_mesh_free(&m);
    ck_assert_int_eq(fbf_mesh_octahedron(3, NULL, &m), FBF_OK);
    assert_sphere_mesh(&m, 3);
    ck_assert_double_eq_tol(surface_area(&m), 9 * 4 * sqrt(3.0), 1e-11);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_icosahedron)
{
    fbf_mesh m;
    double edge = 1 / sin(2 * PI / 5); /* circumradius 1 */
    int t;
    ck_assert_int_eq(fbf_mesh_icosahedron(1, NULL, &m), FBF_OK);
    ck_assert_int_eq(m.vertex_count, 12);
    ck_assert_int_eq(m.triangle_count, 20);
    assert_sphere_mesh(&m, 1);
    ck_assert_double_eq_tol(surface_area(&m), 9.57454, 1e-5);
    ck_assert_double_eq_tol(surface_area(&m), 5 * sqrt(3.0) * edge * edge, 1e-12);
    for (t = 0; t < m.triangle_count; t++) /* regular: every face equilateral with that edge */
        ck_assert_double_eq_tol(triangle_area(&m, t), sqrt(3.0) / 4 * edge * edge, 1e-13);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(test_generator_arguments)
{
    fbf_mesh m;
    const double bad[] = {0, -1, NAN, INFINITY, -INFINITY};
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        dirty(&m);
        ck_assert_int_eq(fbf_mesh_octahedron(bad[i], NULL, &m), FBF_E_INVALID_ARGUMENT);
        ck_assert(is_zeroed(&m));
        dirty(&m);
        ck_assert_int_eq(fbf_mesh_icosahedron(bad[i], NULL, &m), FBF_E_INVALID_ARGUMENT);
        ck_assert(is_zeroed(&m));
        dirty(&m);
        ck_assert_int_eq(fbf_mesh_icosphere(1, bad[i], NULL, &m), FBF_E_INVALID_ARGUMENT);
        ck_assert(is_zeroed(&m));
    }
    dirty(&m);
    ck_assert_int_eq(fbf_mesh_icosphere(-1, 1, NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert(is_zeroed(&m));
    dirty(&m);
    ck_assert_int_eq(fbf_mesh_icosphere(8, 1, NULL, &m), FBF_E_INVALID_ARGUMENT);
    ck_assert(is_zeroed(&m));
    ck_assert_int_eq(fbf_mesh_octahedron(1, NULL, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_icosahedron(1, NULL, NULL), FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_mesh_icosphere(1, 1, NULL, NULL), FBF_E_INVALID_ARGUMENT);
}
END_TEST

/* ---- allocation failures --------------------------------------------------------------------- */

typedef fbf_status (*make_fn)(const fbf_allocator *a, fbf_mesh *out, void *arg);

typedef struct make_case { make_fn make; void *arg; } make_case;

/* One make: a failure leaves the mesh zeroed, a success records the allocator. */
static fbf_status make_alloc_case(const fbf_allocator *a, test_alloc *state, void *ctx)
{
    const make_case *c = ctx;
    fbf_mesh m;
    fbf_status st;
    dirty(&m);
    st = c->make(a, &m, c->arg);
    if (st != FBF_OK) {
        ck_assert_msg(is_zeroed(&m), "allocation %ld failing: the mesh is not zeroed",
                      state->fail_at);
        return st;
    }
    ck_assert(m.allocator.alloc == a->alloc && m.allocator.free == a->free);
    ck_assert_ptr_eq(m.allocator.user, state);
    fbf_mesh_free(&m);
    return st;
}

/* Counts the allocations of a successful make, then fails each of them in turn. */
static void fail_each_allocation(make_fn make, void *arg, long min_calls)
{
    make_case c = {make, arg};
    ck_assert_int_ge(for_each_failing_allocation(make_alloc_case, &c, 100), min_calls);
}

typedef struct text_arg { const char *text; size_t len; } text_arg;

static fbf_status make_from_text(const fbf_allocator *a, fbf_mesh *out, void *arg)
{
    const text_arg *t = arg;
    char err[128];
    fbf_status st = load_bytes_with(t->text, t->len, a, out, err, sizeof err);
    if (st == FBF_E_NOMEM) ck_assert_str_ne(err, "");
    return st;
}

static fbf_status make_icosphere(const fbf_allocator *a, fbf_mesh *out, void *arg)
{
    return fbf_mesh_icosphere(*(const int *)arg, 1, a, out);
}

static fbf_status make_octahedron(const fbf_allocator *a, fbf_mesh *out, void *arg)
{
    (void)arg;
    return fbf_mesh_octahedron(2, a, out);
}

static fbf_status make_icosahedron(const fbf_allocator *a, fbf_mesh *out, void *arg)
{
    (void)arg;
    return fbf_mesh_icosahedron(2, a, out);
}

START_TEST(test_load_allocation_failures)
{
    /* Enough vertices, faces and line length for every array to grow a few times. */
    char *text = malloc(64 * 1024);
    size_t len = 0;
    text_arg arg;
    int i;
    ck_assert_ptr_nonnull(text);
    len += (size_t)sprintf(text + len, "# %0*d\n", 2000, 0);
    for (i = 0; i < 300; i++) len += (size_t)sprintf(text + len, "v %d %d.5 0\n", i, i);
    for (i = 0; i < 298; i++)
        len += (size_t)sprintf(text + len, "f %d %d/1 %d//2\n", i + 1, i + 2, i + 3);
    len += (size_t)sprintf(text + len, "f 1 2 3 4 5 6 7 8 9 10");
    arg.text = text;
    arg.len = len;
    fail_each_allocation(make_from_text, &arg, 6);
    free(text);
}
END_TEST

START_TEST(test_generator_allocation_failures)
{
    int levels[] = {0, 1, 2};
    size_t i;
    for (i = 0; i < sizeof levels / sizeof levels[0]; i++)
        fail_each_allocation(make_icosphere, &levels[i], 2);
    fail_each_allocation(make_octahedron, NULL, 2);
    fail_each_allocation(make_icosahedron, NULL, 2);
}
END_TEST

Suite *mesh_suite(void)
{
    Suite *s = suite_create("mesh");
    TCase *files = tcase_create("public meshes");
    TCase *obj = tcase_create("obj");
    TCase *errors = tcase_create("errors");
    TCase *endless_files = tcase_create("endless files");
    TCase *gen = tcase_create("generators");
    TCase *nomem = tcase_create("allocation failures");

    tcase_add_loop_test(files, test_public_mesh, 0,
                        (int)(sizeof public_meshes / sizeof public_meshes[0]));
    tcase_add_test(files, test_liver_first_vertex);
    tcase_set_timeout(files, 60);
    suite_add_tcase(s, files);

    tcase_add_test(obj, test_face_forms);
    tcase_add_test(obj, test_negative_indices);
    tcase_add_test(obj, test_polygons_fanned);
    tcase_add_test(obj, test_comments_and_other_statements);
    tcase_add_test(obj, test_line_endings);
    tcase_add_test(obj, test_unused_vertices_kept);
    tcase_add_test(obj, test_forward_reference);
    tcase_add_test(obj, test_long_lines);
    tcase_add_test(obj, test_line_too_long);
    tcase_add_test(obj, test_obj_limits_are_the_headers);
    tcase_add_test(obj, test_obj_limits_exact);
    tcase_add_test(obj, test_round_trip);
    tcase_add_test(obj, test_save_errors);
    tcase_add_test(obj, test_free);
    suite_add_tcase(s, obj);

    tcase_add_test(errors, test_missing_file);
    tcase_add_test(errors, test_null_arguments);
    tcase_add_test(errors, test_malformed_lines);
    tcase_add_test(errors, test_malformed_faces);
    tcase_add_test(errors, test_index_out_of_range);
    tcase_add_test(errors, test_not_finite);
    tcase_add_test(errors, test_nul_byte);
    suite_add_tcase(s, errors);

    tcase_add_loop_test(endless_files, test_endless_fifo, 0,
                        (int)(sizeof endless / sizeof endless[0]));
    tcase_set_timeout(endless_files, 60);
    suite_add_tcase(s, endless_files);

    tcase_add_test(gen, test_icosphere_counts);
    tcase_add_test(gen, test_icosphere_radius);
    tcase_add_test(gen, test_icosphere_deterministic);
    tcase_add_test(gen, test_icosphere_edges_even);
    tcase_add_test(gen, test_octahedron);
    tcase_add_test(gen, test_icosahedron);
    tcase_add_test(gen, test_generator_arguments);
    tcase_set_timeout(gen, 60);
    suite_add_tcase(s, gen);

    tcase_add_test(nomem, test_load_allocation_failures);
    tcase_add_test(nomem, test_generator_allocation_failures);
    suite_add_tcase(s, nomem);
    return s;
}
