/* The ABI that can grow (fiberfluid.h, "ABI rules"): a def from an older, smaller header takes
 * the defaults for the fields it lacks; one from a newer, larger header is refused with both
 * versions named; timings are written up to the host's size; the version has one source. */
#include "helpers.h"
#include "suites.h"

#include <stddef.h>
#include <stdio.h>
#include <string.h>

/* A host struct of `size` bytes followed by bytes that are not the host's (0xA5): what an older
 * host's fbf_body_def looks like to this library. */
typedef struct old_host_def {
    unsigned char bytes[sizeof(fbf_body_def) + 64];
} old_host_def;

static const fbf_body_def *truncated_def(old_host_def *h, const fbf_body_def *full, size_t size)
{
    memset(h->bytes, 0xA5, sizeof h->bytes);
    memcpy(h->bytes, full, size);
    memcpy(h->bytes + offsetof(fbf_body_def, struct_size), &size, sizeof size);
    return (const fbf_body_def *)(const void *)h->bytes;
}

static void octahedron_def(fbf_mesh *m, fbf_body_def *def)
{
    ck_assert_int_eq(fbf_mesh_octahedron(1.0, NULL, m), FBF_OK);
    *def = test_def_for_mesh(m);
}

START_TEST(default_def_records_the_header)
{
    fbf_body_def def = fbf_default_body_def();
    ck_assert_uint_eq(def.struct_size, sizeof(fbf_body_def));
    ck_assert_int_eq(def.header_version, FBF_VERSION_NUMBER);
    ck_assert_int_eq(fbf_body_def_init(&def, sizeof def, 12345), FBF_OK);
    ck_assert_int_eq(def.header_version, 12345);
    ck_assert_int_eq(fbf_body_def_init(NULL, sizeof def, FBF_VERSION_NUMBER),
                     FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_body_def_init(&def, 4, FBF_VERSION_NUMBER), FBF_E_INVALID_ARGUMENT);
}
END_TEST

/* An older host: its def ends before fiber_cutoff. The bytes after it (0xA5: a cutoff of
 * about -3e-106, culling on) are not its; the library must use the defaults (no cutoff, no
 * culling: all N(N-1)/2 fibers). */
START_TEST(truncated_def_takes_the_defaults)
{
    const size_t size = offsetof(fbf_body_def, fiber_cutoff);
    old_host_def host;
    fbf_mesh m;
    fbf_body_def full;
    fbf_body *b = NULL;
    char err[256];
    octahedron_def(&m, &full);
    ck_assert_int_eq(fbf_body_create_ex(truncated_def(&host, &full, size), &b, err, sizeof err),
                     FBF_OK);
    ck_assert_int_eq(fbf_body_fiber_count(b), 6 * 5 / 2);
    fbf_body_destroy(b);
    b = NULL;
    /* The same bytes read as a full-size def: the garbage cutoff is taken, and refused. */
    memset((unsigned char *)&full + size, 0xA5, sizeof full - size);
    ck_assert_int_eq(fbf_body_create_ex(&full, &b, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(b);
    ck_assert_ptr_nonnull(strstr(err, "fiber_cutoff"));
    fbf_mesh_free(&m);
}
END_TEST

/* A 0.2.0 host: its def ends with progress_user (sizeof may add padding, which it records as
 * its struct_size). The bytes after (0xA5) would be a volume scheme that is not an fbf_volume;
 * the library takes 0.3.0's defaults for the fields that header lacks. */
START_TEST(def_of_0_2_0_takes_the_new_defaults)
{
    const size_t size = offsetof(fbf_body_def, volume);
    old_host_def host;
    fbf_mesh m;
    fbf_body_def full;
    fbf_body_def *old;
    fbf_body *b = NULL;
    char err[256];
    octahedron_def(&m, &full);
    old = (fbf_body_def *)(void *)truncated_def(&host, &full, size);
    old->header_version = 200;
    ck_assert_int_eq(fbf_body_create_ex(old, &b, err, sizeof err), FBF_OK);
    fbf_body_destroy(b);
    b = NULL;
    old->header_version = FBF_VERSION_NUMBER; /* 0.3.0 with this size: volume is cut off */
    old->struct_size = size + sizeof(int);    /* ... or garbage, if the size says it is there */
    ck_assert_int_eq(fbf_body_create_ex(old, &b, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_msg(strstr(err, "fbf_volume"), "%s", err);
    fbf_mesh_free(&m);
}
END_TEST

/* fbf_body_def_init with an older size writes only that many bytes. */
START_TEST(init_writes_only_the_hosts_bytes)
{
    const size_t size = offsetof(fbf_body_def, solver);
    old_host_def host;
    size_t k;
    memset(host.bytes, 0xA5, sizeof host.bytes);
    ck_assert_int_eq(fbf_body_def_init((fbf_body_def *)(void *)host.bytes, size, 100), FBF_OK);
    for (k = size; k < sizeof host.bytes; k++) ck_assert_uint_eq(host.bytes[k], 0xA5);
    ck_assert_double_eq(((fbf_body_def *)(void *)host.bytes)->young[1], 1.0);
}
END_TEST

/* A newer host: its def is larger than this library's. Refused, both versions named. */
START_TEST(larger_def_is_refused_with_both_versions)
{
    old_host_def host;
    fbf_body_def full;
    fbf_body_def *newer = (fbf_body_def *)(void *)host.bytes;
    fbf_mesh m;
    fbf_body *b = (fbf_body *)&host;
    char err[256], lib[32];
    octahedron_def(&m, &full);
    memset(host.bytes, 0, sizeof host.bytes);
    ck_assert_int_eq(fbf_body_def_init(newer, sizeof full + 16, 1 * 10000 + 4 * 100 + 2),
                     FBF_E_INVALID_ARGUMENT); /* fills what it knows, records size and version */
    ck_assert_uint_eq(newer->struct_size, sizeof full + 16);
    newer->vertex_count = full.vertex_count;
    newer->positions = full.positions;
    newer->triangle_count = full.triangle_count;
    newer->triangles = full.triangles;
    ck_assert_int_eq(fbf_body_create_ex(newer, &b, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(b);
    snprintf(lib, sizeof lib, "fiberfluid %s", FBF_VERSION_STRING);
    ck_assert_msg(strstr(err, "fiberfluid 1.4.2") && strstr(err, lib), "message: %s", err);
    fbf_mesh_free(&m);
}
END_TEST

/* A newer header whose def has no more fields (a release that added functions only) is
 * accepted; one byte more than this library's fields is refused, even where that byte would be
 * this library's tail padding (32-bit ARM: 124 bytes of fields, sizeof 128). */
START_TEST(newer_header_with_the_same_fields)
{
    const size_t fields_end = offsetof(fbf_body_def, poisson_ratio) + sizeof(double);
    old_host_def host;
    fbf_body_def full, *newer = (fbf_body_def *)(void *)host.bytes;
    fbf_mesh m;
    fbf_body *b = NULL;
    char err[256];
    octahedron_def(&m, &full);
    memset(host.bytes, 0, sizeof host.bytes);
    memcpy(host.bytes, &full, sizeof full);
    newer->header_version = FBF_VERSION_NUMBER + 1;
    newer->struct_size = fields_end;
    ck_assert_int_eq(fbf_body_create_ex(newer, &b, err, sizeof err), FBF_OK);
    fbf_body_destroy(b);
    b = NULL;
    newer->struct_size = fields_end + 1;
    ck_assert_int_eq(fbf_body_create_ex(newer, &b, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(b);
    ck_assert_ptr_nonnull(strstr(err, "link the library of that header"));
    /* this library's own version with the same bytes: what is past its fields is padding */
    newer->header_version = FBF_VERSION_NUMBER;
    ck_assert_int_eq(fbf_body_create_ex(newer, &b, err, sizeof err), FBF_OK);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(unset_size_is_refused)
{
    fbf_body_def def;
    fbf_mesh m;
    fbf_body *b = NULL;
    char err[256];
    octahedron_def(&m, &def);
    def.struct_size = 0;
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_nonnull(strstr(err, "fbf_default_body_def"));
    def.struct_size = (size_t)-1;
    ck_assert_int_eq(fbf_body_create_ex(&def, &b, err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert_ptr_null(b);
    fbf_mesh_free(&m);
}
END_TEST

/* A size that ends inside a field (half of the positions pointer) is refused, naming it: the
 * library would copy half a pointer. */
START_TEST(size_inside_a_field_is_refused)
{
    const size_t cuts[3] = {offsetof(fbf_body_def, positions) + 4,
                            offsetof(fbf_body_def, young) + 12,
                            offsetof(fbf_body_def, progress) + 2};
    const char *names[3] = {"positions", "young", "progress"};
    old_host_def host;
    fbf_mesh m;
    fbf_body_def full;
    fbf_body *b = NULL;
    char err[256];
    int k;
    octahedron_def(&m, &full);
    for (k = 0; k < 3; k++) {
        ck_assert_int_eq(fbf_body_create_ex(truncated_def(&host, &full, cuts[k]), &b, err,
                                            sizeof err),
                         FBF_E_INVALID_ARGUMENT);
        ck_assert_ptr_null(b);
        ck_assert_msg(strstr(err, names[k]) != NULL, "message '%s' names no %s", err, names[k]);
    }
    fbf_mesh_free(&m);
}
END_TEST

/* Timings: an older host's smaller struct gets only its bytes, a newer one's extra fields 0. */
START_TEST(timings_written_up_to_the_hosts_size)
{
    struct {
        fbf_timings t;
        double extra[4];
    } bigger;
    unsigned char bytes[sizeof(fbf_timings) + 8];
    fbf_body_def def;
    fbf_mesh m;
    fbf_body *b = NULL;
    size_t k;
    octahedron_def(&m, &def);
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    memset(bytes, 0xA5, sizeof bytes);
    ck_assert_int_eq(fbf_body_get_timings_sized(b, (fbf_timings *)(void *)bytes, sizeof(double)),
                     FBF_OK);
    for (k = sizeof(double); k < sizeof bytes; k++) ck_assert_uint_eq(bytes[k], 0xA5);
    memset(&bigger, 0xA5, sizeof bigger);
    ck_assert_int_eq(fbf_body_get_timings_sized(b, &bigger.t, sizeof bigger), FBF_OK);
    for (k = 0; k < 4; k++) ck_assert_double_eq(bigger.extra[k], 0.0);
    ck_assert_int_eq(fbf_body_get_timings(b, &bigger.t), FBF_OK);
    ck_assert_int_eq(fbf_body_get_timings_sized(b, &bigger.t, 0), FBF_E_INVALID_ARGUMENT);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

START_TEST(one_version)
{
    char text[32];
    snprintf(text, sizeof text, "%d.%d.%d", FBF_VERSION_MAJOR, FBF_VERSION_MINOR,
             FBF_VERSION_PATCH);
    ck_assert_str_eq(FBF_VERSION_STRING, text);
    ck_assert_int_eq(fbf_version(), FBF_VERSION_NUMBER);
}
END_TEST

Suite *abi_suite(void)
{
    Suite *s = suite_create("abi");
    TCase *t = tcase_create("abi");
    tcase_add_test(t, default_def_records_the_header);
    tcase_add_test(t, truncated_def_takes_the_defaults);
    tcase_add_test(t, def_of_0_2_0_takes_the_new_defaults);
    tcase_add_test(t, init_writes_only_the_hosts_bytes);
    tcase_add_test(t, larger_def_is_refused_with_both_versions);
    tcase_add_test(t, newer_header_with_the_same_fields);
    tcase_add_test(t, unset_size_is_refused);
    tcase_add_test(t, size_inside_a_field_is_refused);
    tcase_add_test(t, timings_written_up_to_the_hosts_size);
    tcase_add_test(t, one_version);
    suite_add_tcase(s, t);
    return s;
}
