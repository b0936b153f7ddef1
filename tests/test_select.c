/* fbf_select_vertices (src/select.c): the selection words of the command line, on a small
 * point set whose answers are counted by hand, and their errors. */
#include "helpers.h"
#include "suites.h"

#include <float.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* Ten points on the z axis, z = 0, 1, ..., 9 (x = i % 2, y = -i). */
static double pts[30];

static void setup_points(void)
{
    int i;
    for (i = 0; i < 10; i++) pts[3 * i] = i % 2, pts[3 * i + 1] = -i, pts[3 * i + 2] = i;
}

/* The selected vertices of spec as a bit mask (bit i: vertex i); -1 on failure. */
static long selected(const char *spec, unsigned *axes)
{
    unsigned char mark[10];
    char err[FBF_ERROR_SIZE];
    int i, count = -1;
    long bits = 0;
    if (fbf_select_vertices(spec, 10, pts, 2, mark, &count, axes, err, sizeof err) != FBF_OK)
        return -1;
    for (i = 0; i < 10; i++) {
        ck_assert(mark[i] == 0 || mark[i] == 1);
        if (mark[i]) bits |= 1L << i;
    }
    ck_assert_int_eq(count, __builtin_popcountl((unsigned long)bits));
    return bits;
}

START_TEST(words)
{
    unsigned axes = 0;
    setup_points();
    ck_assert_int_eq(selected("all", &axes), 0x3ff);
    ck_assert_uint_eq(axes, FBF_AXIS_ALL);
    ck_assert_int_eq(selected("z>6.5", NULL), 0x380);        /* 7, 8, 9 */
    ck_assert_int_eq(selected("z>=7", NULL), 0x380);         /* 7, 8, 9 */
    ck_assert_int_eq(selected("z<=1", NULL), 0x3);           /* 0, 1 */
    ck_assert_int_eq(selected("z>7", NULL), 0x300);          /* strict: 8, 9 */
    ck_assert_int_eq(selected("z<=1e-400", NULL), 0x1);      /* 1e-400 underflows to 0: z <= 0 */
    ck_assert_int_eq(selected("z>1e-320", NULL), 0x3fe);     /* a subnormal is a number */
    ck_assert_int_eq(selected("z<2", NULL), 0x3);            /* 0, 1 */
    ck_assert_int_eq(selected("x>0.5&z<5", NULL), 0xa);      /* 1, 3 */
    ck_assert_int_eq(selected("top", NULL), 0x200);          /* z >= 9 - 0.45 */
    ck_assert_int_eq(selected("top=0.25", NULL), 0x380);     /* z >= 6.75 */
    ck_assert_int_eq(selected("bottom=0.25", NULL), 0x7);    /* z <= 2.25 */
    ck_assert_int_eq(selected("index:0,5,7-9", NULL), 0x3a1);
    ck_assert_int_eq(selected("index:2-4&x>0.5", NULL), 0x8);
    ck_assert_int_eq(selected("nearest:0.9,-3.2,3.4", &axes), 0x8);
    ck_assert_int_eq(selected("nearest:0,-4,4.4:xy", &axes), 0x10);
    ck_assert_uint_eq(axes, FBF_AXIS_X | FBF_AXIS_Y);
    ck_assert_int_eq(selected("z>1:z", &axes), 0x3fc);
    ck_assert_uint_eq(axes, FBF_AXIS_Z);
    ck_assert_int_eq(selected("z>99", NULL), 0); /* none is not an error */
}
END_TEST

START_TEST(up_axis)
{
    unsigned char mark[10];
    int count = 0;
    setup_points();
    /* up = y (y = -i): top is the vertex of y = 0 */
    ck_assert_int_eq(fbf_select_vertices("top", 10, pts, 1, mark, &count, NULL, NULL, 0), FBF_OK);
    ck_assert_int_eq(count, 1);
    ck_assert_int_eq(mark[0], 1);
}
END_TEST

/* Each refusal: the status, a message naming the problem, and mark all 0. */
static void refused(const char *spec, unsigned *axes, fbf_status want, const char *words)
{
    unsigned char mark[10];
    char err[FBF_ERROR_SIZE] = "";
    int i, count = 7;
    memset(mark, 9, sizeof mark);
    ck_assert_int_eq(fbf_select_vertices(spec, 10, pts, 2, mark, &count, axes, err, sizeof err),
                     want);
    ck_assert_msg(strstr(err, words) != NULL, "'%s': message '%s' lacks '%s'", spec, err, words);
    ck_assert_int_eq(count, 0);
    for (i = 0; i < 10; i++) ck_assert_int_eq(mark[i], 0);
}

START_TEST(errors)
{
    unsigned axes;
    char err[FBF_ERROR_SIZE];
    unsigned char mark[10];
    setup_points();
    refused("w>3", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term 'w>3'");
    refused("top=-1", &axes, FBF_E_INVALID_ARGUMENT, "a fraction >= 0");
    refused("index:3-12", &axes, FBF_E_INVALID_ARGUMENT, "index 3-12 out of range");
    refused("index:10", &axes, FBF_E_INVALID_ARGUMENT, "index 10 out of range");
    refused("index:1,,2", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term");
    refused("nearest:1,2", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term");
    refused("z>1e999", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term");
    refused("z>1:xy", NULL, FBF_E_INVALID_ARGUMENT, "no axes suffix here");
    refused("all&all&all&all&all", &axes, FBF_E_INVALID_ARGUMENT, "at most 4 terms");
    refused(":xyz", &axes, FBF_E_INVALID_ARGUMENT, "empty selection");
    refused("z>1&", &axes, FBF_E_INVALID_ARGUMENT, "an empty term");
    refused("&z>1", &axes, FBF_E_INVALID_ARGUMENT, "an empty term");
    refused("z>1&&x<0", &axes, FBF_E_INVALID_ARGUMENT, "an empty term");
    refused("index:1-2-3", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term");
    refused("index:5-3", &axes, FBF_E_INVALID_ARGUMENT, "index range 5-3 runs backwards");
    refused(" z>1", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term");
    refused("z> 1", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term");
    refused("z>1 ", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term");
    refused("z>0x10", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term");
    refused("z>inf", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term");
    refused("z>1,5", &axes, FBF_E_INVALID_ARGUMENT, "bad selection term");
    /* the grammar alone: no positions, index ranges not checked */
    ck_assert_int_eq(fbf_select_vertices("index:99&z>1:x", 0, NULL, 0, NULL, NULL, &axes, err,
                                         sizeof err), FBF_OK);
    ck_assert_uint_eq(axes, FBF_AXIS_X);
    ck_assert_int_eq(fbf_select_vertices("q", 0, NULL, 0, NULL, NULL, &axes, err, sizeof err),
                     FBF_E_INVALID_ARGUMENT);
    /* a backwards range is the grammar's (fuzz_obj, corpus/obj/select_backwards_range.obj) */
    ck_assert_int_eq(fbf_select_vertices("index:0,22147483647-4", 0, NULL, 0, NULL, NULL, &axes,
                                         err, sizeof err), FBF_E_INVALID_ARGUMENT);
    ck_assert(strstr(err, "runs backwards") != NULL);
    ck_assert_int_eq(fbf_select_vertices(NULL, 10, pts, 2, mark, NULL, NULL, err, sizeof err),
                     FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_select_vertices("all", 10, pts, 3, mark, NULL, NULL, NULL, 0),
                     FBF_E_INVALID_ARGUMENT);
    ck_assert_int_eq(fbf_select_vertices("all", 10, NULL, 2, mark, NULL, NULL, err, sizeof err),
                     FBF_E_INVALID_ARGUMENT);
    pts[7] = NAN;
    ck_assert_int_eq(fbf_select_vertices("all", 10, pts, 2, mark, NULL, NULL, err, sizeof err),
                     FBF_E_NOT_FINITE);
    ck_assert(strstr(err, "vertex 2") != NULL);
}
END_TEST

/* The numbers read the same whatever LC_NUMERIC says (a host may run in a German locale, where
 * strtod reads "0,5"): de_DE when the system has it (LOCPATH: make test compiles one into the
 * build folder when localedef can), otherwise a note and nothing checked. */
START_TEST(locale_independent)
{
    const char *old = setlocale(LC_NUMERIC, NULL);
    char saved[64];
    snprintf(saved, sizeof saved, "%s", old ? old : "C");
    setup_points();
    if (!setlocale(LC_NUMERIC, "de_DE.UTF-8") && !setlocale(LC_NUMERIC, "de_DE.utf8")) {
        test_skip("the de_DE locale (localedef), for the decimal comma");
        return;
    }
    ck_assert_str_eq(localeconv()->decimal_point, ",");
    ck_assert_int_eq(selected("z>6.5", NULL), 0x380);
    ck_assert_int_eq(selected("nearest:0.9,-3.2,3.4", NULL), 0x8);
    ck_assert_int_eq(selected("top=0.25", NULL), 0x380);
    refused("z>6,5", NULL, FBF_E_INVALID_ARGUMENT, "bad selection term");
    setlocale(LC_NUMERIC, saved);
}
END_TEST

/* Found by tests/fuzz/fuzz_api.c (call 25, corpus/api/crash-select-trailing-amp.bin): a '&'
 * at the end was read as nothing, "z>1&" as "z>1", where "z>1&&z<5" and "&z>1" are refused. */
START_TEST(trailing_ampersand)
{
    unsigned axes;
    setup_points();
    refused("z>1&", &axes, FBF_E_INVALID_ARGUMENT, "an empty term");
    refused("z>1&:x", &axes, FBF_E_INVALID_ARGUMENT, "an empty term");
    refused("all&all&all&all&", &axes, FBF_E_INVALID_ARGUMENT, "an empty term");
    ck_assert_int_eq(selected("z>1&z<3", NULL), 0x4);
}
END_TEST

/* The selection of points far out (fuzz_api, corpus/api/crash-select-band-overflow.bin and
 * crash-select-nearest-overflow.bin): a host's positions, not a body's (create keeps an extent
 * below 1e50). top took every vertex when hi - lo overflowed (an edge of -inf), nearest the
 * first vertex when every squared distance overflowed, or underflowed to 0. */
START_TEST(far_and_tiny_points)
{
    const double z4[12] = {0, 0, -DBL_MAX, 0, 0, -0.5 * DBL_MAX, 0, 0, 0.5 * DBL_MAX,
                           0, 0, DBL_MAX};
    const double x2[6] = {-1e300, 0, 0, 1e300, 0, 0};
    const double x3[9] = {0, 0, 0, 3e-300, 0, 0, 1e-300, 0, 0};
    unsigned char mark[4];
    int count;
    ck_assert_int_eq(fbf_select_vertices("top", 4, z4, 2, mark, &count, NULL, NULL, 0), FBF_OK);
    ck_assert_int_eq(count, 1); /* the edge is 0.9 DBL_MAX */
    ck_assert_int_eq(mark[3], 1);
    ck_assert_int_eq(fbf_select_vertices("bottom=0.3", 4, z4, 2, mark, &count, NULL, NULL, 0),
                     FBF_OK);
    ck_assert_int_eq(count, 2); /* -0.4 DBL_MAX */
    ck_assert(mark[0] && mark[1]);
    /* found by fuzz_obj (corpus/obj/select_far_coordinates.obj): 2 (f h) overflowed for f < 1 */
    ck_assert_int_eq(fbf_select_vertices("top=0.999", 4, z4, 2, mark, &count, NULL, NULL, 0),
                     FBF_OK);
    ck_assert_int_eq(count, 3); /* -0.998 DBL_MAX */
    ck_assert_int_eq(mark[0], 0);
    ck_assert_int_eq(fbf_select_vertices("bottom=0.999", 4, z4, 2, mark, &count, NULL, NULL, 0),
                     FBF_OK);
    ck_assert_int_eq(count, 3);
    ck_assert_int_eq(mark[3], 0);
    ck_assert_int_eq(fbf_select_vertices("top=1", 4, z4, 2, mark, &count, NULL, NULL, 0), FBF_OK);
    ck_assert_int_eq(count, 4);
    ck_assert_int_eq(fbf_select_vertices("top=0", 4, z4, 2, mark, &count, NULL, NULL, 0), FBF_OK);
    ck_assert_int_eq(count, 1);
    ck_assert_int_eq(fbf_select_vertices("nearest:1e308,0,0", 2, x2, 2, mark, &count, NULL, NULL,
                                         0), FBF_OK);
    ck_assert_int_eq(count, 1);
    ck_assert_int_eq(mark[1], 1);
    ck_assert_int_eq(fbf_select_vertices("nearest:1.1e-300,0,0", 3, x3, 2, mark, &count, NULL,
                                         NULL, 0), FBF_OK);
    ck_assert_int_eq(count, 1);
    ck_assert_int_eq(mark[2], 1);
    /* fuzz_obj (corpus/obj/select_subnormal_beside_huge.obj, CI of issue 23): subnormal
     * distances beside a coordinate of 1.7e308, where no scaling by one power of 2 fits both */
    {
        const double x4[12] = {0, 0, 0, 1.7e308, 0, 0, 1e-320, 2e-320, 0, 0, -1.7e308, 0};
        ck_assert_int_eq(fbf_select_vertices("nearest:1e-320,1.9e-320,0", 4, x4, 2, mark, &count,
                                             NULL, NULL, 0), FBF_OK);
        ck_assert_int_eq(count, 1);
        ck_assert_int_eq(mark[2], 1);
        ck_assert_int_eq(fbf_select_vertices("nearest:0,-1e308,0", 4, x4, 2, mark, &count,
                                             NULL, NULL, 0), FBF_OK);
        ck_assert_int_eq(mark[3], 1); /* 0.7e308 away; the origin 1e308 (squares overflow) */
        ck_assert_int_eq(fbf_select_vertices("nearest:1.6e308,1e-300,0", 4, x4, 2, mark, &count,
                                             NULL, NULL, 0), FBF_OK);
        ck_assert_int_eq(mark[1], 1);
    }
    /* an exact match stays the first of equals */
    ck_assert_int_eq(fbf_select_vertices("nearest:0,0,0", 3, x3, 2, mark, &count, NULL, NULL, 0),
                     FBF_OK);
    ck_assert_int_eq(mark[0], 1);
}
END_TEST

Suite *select_suite(void)
{
    Suite *s = suite_create("select");
    TCase *tc = tcase_create("select");
    tcase_add_test(tc, words);
    tcase_add_test(tc, up_axis);
    tcase_add_test(tc, errors);
    tcase_add_test(tc, locale_independent);
    tcase_add_test(tc, trailing_ampersand);
    tcase_add_test(tc, far_and_tiny_points);
    suite_add_tcase(s, tc);
    return s;
}
