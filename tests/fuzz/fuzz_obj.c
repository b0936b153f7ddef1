/* libFuzzer target: the OBJ reader (fbf_mesh_load_obj) on arbitrary bytes.
 *
 * The input is written to a file with a fixed per-process name under $TMPDIR (or /tmp): the
 * reader takes a path and src/mesh_obj.c has no parse-from-memory entry point. Then:
 *  - a failed load must return a known status, leave *out zeroed, write a message and leak
 *    nothing (the counting allocator of fuzz_common.h);
 *  - a successful load must give valid indices and finite positions, and the same load with one
 *    of its allocations failing must report FBF_E_NOMEM, zeroed and without a leak;
 *  - fbf_mesh_save_obj then fbf_mesh_load_obj must give back the same mesh, bit for bit;
 *  - fbf_body_create_ex on the mesh (defaults, and with cull_concave for small meshes) must return
 *    a status; a body it makes is stepped once under gravity with one vertex fixed, and must stay
 *    finite, or fail and stay as it was. */
#define _POSIX_C_SOURCE 200809L

#include "fuzz_common.h"
#include "fuzz_select.h"

#include <stddef.h>
#include <stdint.h>
#include <unistd.h>

/* Bodies larger than these are only created, not stepped (keeps one run fast). */
#define STEP_MAX_VERTICES 200
#define CULL_MAX_VERTICES 60

static char in_path[512], out_path[512];

static void remove_files(void)
{
    if (in_path[0]) remove(in_path);
    if (out_path[0]) remove(out_path);
}

static void make_paths(void)
{
    const char *dir = getenv("TMPDIR");
    if (in_path[0]) return;
    if (!dir || !dir[0]) dir = "/tmp";
    snprintf(in_path, sizeof in_path, "%s/fbf-fuzz-obj-%ld.obj", dir, (long)getpid());
    snprintf(out_path, sizeof out_path, "%s/fbf-fuzz-obj-%ld-saved.obj", dir, (long)getpid());
    atexit(remove_files);
}

static void write_input(const uint8_t *data, size_t size)
{
    FILE *f = fopen(in_path, "wb");
    FUZZ_CHECK(f != NULL, "cannot create %s", in_path);
    FUZZ_CHECK(size == 0 || fwrite(data, 1, size, f) == size, "cannot write %s", in_path);
    FUZZ_CHECK(fclose(f) == 0, "cannot close %s", in_path);
}

/* FNV-1a of the input: picks which allocation fails, deterministically per input. */
static uint32_t hash(const uint8_t *data, size_t size)
{
    uint32_t h = 2166136261u;
    size_t i;
    for (i = 0; i < size; i++) h = (h ^ data[i]) * 16777619u;
    return h;
}

static void check_mesh(const fbf_mesh *m)
{
    long i, bad;
    FUZZ_CHECK(m->vertex_count >= 0 && m->triangle_count >= 0, "counts %d %d", m->vertex_count,
               m->triangle_count);
    FUZZ_CHECK(m->vertex_count == 0 || m->positions, "no positions for %d vertices",
               m->vertex_count);
    FUZZ_CHECK(m->triangle_count == 0 || m->triangles, "no triangles array for %d",
               m->triangle_count);
    for (i = 0; i < 3L * m->triangle_count; i++)
        FUZZ_CHECK(m->triangles[i] >= 0 && m->triangles[i] < m->vertex_count,
                   "triangle %ld corner %ld: index %d of %d vertices", i / 3, i % 3,
                   m->triangles[i], m->vertex_count);
    bad = fuzz_first_non_finite(m->positions, 3 * (size_t)m->vertex_count);
    FUZZ_CHECK(bad < 0, "position %ld is not finite", bad);
}

static void load_fails_cleanly(fbf_status st, const fbf_mesh *m, const char *err,
                               const fuzz_alloc *a)
{
    FUZZ_CHECK(fuzz_known_status(st), "unknown status %d", (int)st);
    FUZZ_CHECK(fuzz_all_zero(m, sizeof *m), "a failed load (%s) left *out non-zero",
               fbf_status_string(st));
    FUZZ_CHECK(err[0] != '\0', "a failed load (%s) gave no message", fbf_status_string(st));
    FUZZ_CHECK(memchr(err, '\0', 256) != NULL, "message not terminated");
    FUZZ_CHECK(a->live == 0, "a failed load (%s) leaked %ld blocks", fbf_status_string(st),
               a->live);
}

/* A failed load again, into a message buffer of `size` bytes (0 .. 15) inside guard bytes, and
 * with no buffer at all: the message is cut and terminated, nothing past it is written. */
static void short_messages(fbf_status expected, size_t size)
{
    char buf[64];
    fbf_mesh m;
    size_t i;
    fbf_status st;
    memset(buf, '#', sizeof buf);
    st = fbf_mesh_load_obj(in_path, NULL, &m, buf + 16, size);
    FUZZ_CHECK(st == expected, "the same load returned %s, then %s", fbf_status_string(expected),
               fbf_status_string(st));
    for (i = 0; i < sizeof buf; i++)
        if (i < 16 || i >= 16 + size)
            FUZZ_CHECK(buf[i] == '#', "a message of %lu bytes wrote byte %ld", (unsigned long)size,
                       (long)i - 16);
    if (size) FUZZ_CHECK(memchr(buf + 16, '\0', size) != NULL, "a cut message not terminated");
    st = fbf_mesh_load_obj(in_path, NULL, &m, NULL, 0);
    FUZZ_CHECK(st == expected, "without a message buffer the load returned %s",
               fbf_status_string(st));
    st = fbf_mesh_load_obj(in_path, NULL, &m, NULL, 100);
    FUZZ_CHECK(st == expected, "with NULL and size 100 the load returned %s",
               fbf_status_string(st));
}

/* Loads the input again with allocation number k (1-based) failing. */
static void load_with_failing_allocation(long k)
{
    fuzz_alloc a = {0, 0, 0, 0};
    fbf_allocator al = fuzz_allocator(&a);
    fbf_mesh m;
    char err[256];
    fbf_status st;
    a.fail_at = k;
    memset(&m, 0x5a, sizeof m);
    st = fbf_mesh_load_obj(in_path, &al, &m, err, sizeof err);
    FUZZ_CHECK(a.hit, "allocation %ld was not reached the second time", k);
    FUZZ_CHECK(st == FBF_E_NOMEM, "allocation %ld failed but the load returned %s", k,
               fbf_status_string(st));
    load_fails_cleanly(st, &m, err, &a);
}

static void round_trip(const fbf_mesh *m)
{
    fbf_mesh back;
    char err[256];
    fbf_status st = fbf_mesh_save_obj(out_path, m);
    FUZZ_CHECK(st == FBF_OK, "saving a loaded mesh: %s", fbf_status_string(st));
    st = fbf_mesh_load_obj(out_path, NULL, &back, err, sizeof err);
    FUZZ_CHECK(st == FBF_OK, "loading a saved mesh: %s (%s)", fbf_status_string(st), err);
    FUZZ_CHECK(back.vertex_count == m->vertex_count && back.triangle_count == m->triangle_count,
               "round trip: %d/%d vertices, %d/%d triangles", back.vertex_count,
               m->vertex_count, back.triangle_count, m->triangle_count);
    FUZZ_CHECK(fuzz_same_bits(back.positions, m->positions,
                              3 * (size_t)m->vertex_count * sizeof(double)),
               "round trip changed positions");
    FUZZ_CHECK(fuzz_same_bits(back.triangles, m->triangles,
                              3 * (size_t)m->triangle_count * sizeof(int)),
               "round trip changed triangles");
    fbf_mesh_free(&back);
}

/* One fixed vertex, gravity, one increment: must succeed finite or fail unchanged. */
static void step_once(fbf_body *b, int n)
{
    const double g[3] = {0.0, 0.0, -1.0};
    double *before = calloc(3 * (size_t)n, sizeof *before);
    double *after = calloc(3 * (size_t)n, sizeof *after);
    double p0, p1;
    long bad;
    fbf_status st;
    FUZZ_CHECK(before && after, "out of memory in the harness");
    FUZZ_CHECK(fbf_body_fix(b, 0, FBF_AXIS_ALL) == FBF_OK, "fix: %s", fbf_body_last_error(b));
    FUZZ_CHECK(fbf_body_set_acceleration(b, g) == FBF_OK, "accel: %s", fbf_body_last_error(b));
    FUZZ_CHECK(fbf_body_get_positions(b, before) == FBF_OK, "get_positions");
    p0 = fbf_body_pressure(b);
    st = fbf_body_step(b, 1);
    FUZZ_CHECK(fuzz_known_status(st), "unknown status %d", (int)st);
    FUZZ_CHECK(fbf_body_get_positions(b, after) == FBF_OK, "get_positions");
    p1 = fbf_body_pressure(b);
    if (st == FBF_OK) {
        bad = fuzz_first_non_finite(after, 3 * (size_t)n);
        FUZZ_CHECK(bad < 0, "a successful step left position %ld = %g", bad, after[bad]);
        FUZZ_CHECK(isfinite(p1), "a successful step left P = %g", p1);
        FUZZ_CHECK(isfinite(fbf_body_volume(b)), "a successful step left volume %g",
                   fbf_body_volume(b));
    } else {
        FUZZ_CHECK(fbf_body_last_error(b)[0] != '\0', "failed step (%s) without a message",
                   fbf_status_string(st));
        FUZZ_CHECK(fuzz_same_bits(before, after, 3 * (size_t)n * sizeof(double)),
                   "a failed step (%s) moved the body", fbf_status_string(st));
        FUZZ_CHECK(fuzz_same_bits(&p0, &p1, sizeof p0), "a failed step changed P");
    }
    free(before);
    free(after);
}

/* fbf_mesh_check and fbf_mesh_repair on a loaded mesh: a message exactly when the check fails;
 * the repaired copy has no unused, coincident, repeated or duplicate entries left, its own check
 * is the status repair gave, and repairing it again changes nothing; no block left live. */
static void check_and_repair(const fbf_mesh *m, fuzz_alloc *a)
{
    fbf_allocator al = fuzz_allocator(a);
    const long live = a->live; /* the mesh's own blocks */
    fbf_mesh_report r, after, again;
    fbf_mesh out, twice;
    fbf_status st = fbf_mesh_check(m, 0.0, &r), rs, rs2;
    FUZZ_CHECK(st == FBF_OK || st == FBF_E_BAD_MESH, "check: %s", fbf_status_string(st));
    FUZZ_CHECK((st == FBF_OK) == (r.message[0] == '\0'), "check %s with message '%.60s'",
               fbf_status_string(st), r.message);
    rs = fbf_mesh_repair(m, 0.0, &al, &out, &after);
    FUZZ_CHECK(rs == FBF_OK || rs == FBF_E_BAD_MESH, "repair: %s", fbf_status_string(rs));
    FUZZ_CHECK(after.unused_vertices == 0 && after.coincident_vertices == 0 &&
                   after.repeated_vertex_triangles == 0 && after.duplicate_triangles == 0 &&
                   after.bad_indices == 0,
               "repair left %d unused, %d coincident, %d repeated, %d duplicate, %d bad",
               after.unused_vertices, after.coincident_vertices,
               after.repeated_vertex_triangles, after.duplicate_triangles, after.bad_indices);
    FUZZ_CHECK(fbf_mesh_check(&out, 0.0, &again) == rs, "the repaired mesh checks otherwise");
    rs2 = fbf_mesh_repair(&out, 0.0, &al, &twice, NULL);
    FUZZ_CHECK(rs2 == rs && twice.vertex_count == out.vertex_count &&
                   twice.triangle_count == out.triangle_count,
               "repairing twice changed the mesh (%d %d -> %d %d)", out.vertex_count,
               out.triangle_count, twice.vertex_count, twice.triangle_count);
    if (st == FBF_OK)
        FUZZ_CHECK(out.vertex_count == m->vertex_count && out.triangle_count == m->triangle_count,
                   "repair changed a valid mesh");
    fbf_mesh_free(&twice);
    fbf_mesh_free(&out);
    FUZZ_CHECK(a->live == live, "check and repair left %ld blocks", a->live - live);
}

static void make_body(const fbf_mesh *m, int cull)
{
    fbf_body_def def = fbf_default_body_def();
    fbf_body *b = (fbf_body *)&def; /* must become NULL on failure */
    char err[256];
    fbf_status st;
    def.vertex_count = m->vertex_count;
    def.positions = m->positions;
    def.triangle_count = m->triangle_count;
    def.triangles = m->triangles;
    def.cull_concave = cull;
    st = fbf_body_create_ex(&def, &b, err, sizeof err);
    FUZZ_CHECK(fuzz_known_status(st), "unknown status %d", (int)st);
    if (st != FBF_OK) {
        FUZZ_CHECK(b == NULL, "a failed create (%s) left *out set", fbf_status_string(st));
        FUZZ_CHECK(err[0] != '\0', "a failed create (%s) gave no message", fbf_status_string(st));
        return;
    }
    FUZZ_CHECK(b != NULL, "create succeeded without a body");
    FUZZ_CHECK(fbf_body_vertex_count(b) == m->vertex_count, "vertex count %d, mesh %d",
               fbf_body_vertex_count(b), m->vertex_count);
    FUZZ_CHECK(isfinite(fbf_body_volume(b)) && fbf_body_volume(b) > 0.0,
               "a body was made with volume %g", fbf_body_volume(b));
    if (m->vertex_count <= STEP_MAX_VERTICES) step_once(b, m->vertex_count);
    fbf_body_destroy(b);
}

/* The "#sel SPEC" lines of the input (comments to the reader): fbf_select_vertices of SPEC on
 * the loaded mesh, up axis the line's number % 3 (check_selection, fuzz_select.h). The OBJ's
 * coordinates are any finite doubles (1e308, subnormals): the selection's arithmetic at any
 * scale. At most 8 lines, 120 characters each. */
static void select_lines(const uint8_t *data, size_t size, const fbf_mesh *m)
{
    size_t at = 0;
    int lines = 0;
    while (at + 5 <= size && lines < 8) {
        const uint8_t *nl = memchr(data + at, '\n', size - at);
        const size_t end = nl ? (size_t)(nl - data) : size;
        if (memcmp(data + at, "#sel ", 5) == 0) {
            char spec[121];
            size_t len = end - at - 5;
            if (len > 120) len = 120;
            memcpy(spec, data + at + 5, len);
            spec[len] = '\0';
            if (len && spec[len - 1] == '\r') spec[len - 1] = '\0';
            check_selection(spec, m->vertex_count, m->positions, lines++ % 3);
        }
        at = end + 1;
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_alloc a = {0, 0, 0, 0};
    fbf_allocator al = fuzz_allocator(&a);
    fbf_mesh m;
    char err[256];
    fbf_status st;
    make_paths();
    write_input(data, size);
    memset(&m, 0x5a, sizeof m); /* a failed load must zero it */
    memset(err, 'x', sizeof err);
    st = fbf_mesh_load_obj(in_path, &al, &m, err, sizeof err);
    if (st != FBF_OK) {
        load_fails_cleanly(st, &m, err, &a);
        short_messages(st, hash(data, size) % 16u);
        if (a.count > 0 && st != FBF_E_NOMEM) {
            /* the allocations before the parse error: one of them failing must win */
            load_with_failing_allocation(1 + (long)(hash(data, size) % (uint32_t)a.count));
        }
        return 0;
    }
    FUZZ_CHECK(err[0] == '\0', "a successful load left the message '%.60s'", err);
    check_mesh(&m);
    select_lines(data, size, &m);
    FUZZ_CHECK(a.count > 0, "a load without any allocation");
    load_with_failing_allocation(1 + (long)(hash(data, size) % (uint32_t)a.count));
    round_trip(&m);
    check_and_repair(&m, &a);
    make_body(&m, 0);
    if (m.vertex_count <= CULL_MAX_VERTICES) make_body(&m, 1);
    fbf_mesh_free(&m);
    FUZZ_CHECK(a.live == 0, "fbf_mesh_free left %ld blocks", a.live);
    FUZZ_CHECK(fuzz_all_zero(&m, sizeof m), "fbf_mesh_free did not zero the mesh");
    return 0;
}
