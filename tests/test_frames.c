/* Lean drag frames (src/body_frame.c) against the full path, their fold check, and the cached
 * read-outs (reactions, grab forces) against fresh computations. */
#include "helpers.h"
#include "suites.h"

#include "body.h"      /* the frames' reference, a fresh computation of the reactions */
#include "reactions.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The icosphere of 642 vertices or liver2. */
static void frame_mesh(int liver, fbf_mesh *m)
{
    char path[1024], err[256] = "";
    fbf_status st = liver ? fbf_mesh_load_obj(test_mesh_path("liver2.obj", path, sizeof path),
                                              NULL, m, err, sizeof err)
                          : fbf_mesh_icosphere(3, 1.0, NULL, m);
    ck_assert_msg(st == FBF_OK, "%s (%s)", fbf_status_string(st), err);
}

static void lo_hi(const fbf_mesh *m, double *lo, double *hi, int *lowest)
{
    int i;
    *lo = HUGE_VAL, *hi = -HUGE_VAL, *lowest = 0;
    for (i = 0; i < m->vertex_count; i++) {
        if (m->positions[3 * i + 2] < *lo) *lo = m->positions[3 * i + 2], *lowest = i;
        *hi = fmax(*hi, m->positions[3 * i + 2]);
    }
}

/* A linear body of the test material on m, its top tenth fixed; cap 0: the full path. */
static fbf_body *frame_body(const fbf_mesh *m, size_t cap, double max_move)
{
    fbf_body_def def = test_def_for_mesh(m);
    fbf_body *b = NULL;
    double lo, hi;
    int low;
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 1.0;
    def.column_cache_bytes = cap;
    if (max_move > 0.0) def.max_increment_displacement = max_move;
    ck_assert_int_eq(fbf_body_create(&def, &b), FBF_OK);
    lo_hi(m, &lo, &hi, &low);
    ck_assert_int_eq(test_fix_z_at_least(b, m, hi - 0.1 * (hi - lo)), FBF_OK);
    return b;
}

/* Frame k of the drag of the lowest vertex: gravity, a force along (sx, 0, sz) times k, or
 * (k < 0) times 1.25^-k. */
static fbf_status drag(fbf_body *b, const fbf_mesh *m, int k, double sx, double sz)
{
    const double g[3] = {0.0, 0.0, -0.5};
    double lo, hi, f[3];
    int low;
    lo_hi(m, &lo, &hi, &low);
    f[0] = sx * (k < 0 ? pow(1.25, -k) : k) * (hi - lo), f[1] = 0.0;
    f[2] = sz * (k < 0 ? pow(1.25, -k) : k) * (hi - lo);
    ck_assert_int_eq(fbf_body_set_acceleration(b, g), FBF_OK);
    ck_assert_int_eq(fbf_body_set_force(b, low, f), FBF_OK);
    return fbf_body_step(b, 1);
}

/* Frames equal the full path's (the solve, the volume Newton on the faces, the whole fold
 * check) to 1e-12: positions of |u|, volume, pressure, the vertex areas of the lazy geometry. */
START_TEST(frames_equal_full_path)
{
    fbf_mesh m;
    fbf_body *lean, *full;
    int k, i, local = 0;
    frame_mesh(_i, &m);
    lean = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 0.0);
    full = frame_body(&m, 0, 0.0);
    for (k = 1; k <= 12; k++) {
        double *xa, *xb, *sa, *sb, du = 0.0, u = 0.0, ds = 0.0, s = 0.0;
        ck_assert_int_eq(drag(lean, &m, k, 0.004, -0.002), FBF_OK);
        ck_assert_int_eq(drag(full, &m, k, 0.004, -0.002), FBF_OK);
        if (k > 1) ck_assert_int_eq(test_stats(lean).column_solves, 1);
        ck_assert_int_eq(test_stats(full).column_solves, 0);
        xa = test_positions(lean), xb = test_positions(full);
        for (i = 0; i < 3 * m.vertex_count; i++) {
            du = fmax(du, fabs(xa[i] - xb[i]));
            u = fmax(u, fabs(xb[i] - m.positions[i]));
        }
        ck_assert_msg(du <= 1e-12 * u, "frame %d: %.3g of |u|", k, du / u);
        sa = malloc(3 * (size_t)m.vertex_count * sizeof *sa);
        sb = malloc(3 * (size_t)m.vertex_count * sizeof *sb);
        ck_assert_int_eq(fbf_body_get_vertex_areas(lean, sa), FBF_OK);
        ck_assert_int_eq(fbf_body_get_vertex_areas(full, sb), FBF_OK);
        for (i = 0; i < 3 * m.vertex_count; i++) {
            ds = fmax(ds, fabs(sa[i] - sb[i]));
            s = fmax(s, fabs(sb[i]));
        }
        ck_assert_msg(ds <= 1e-12 * s, "frame %d: areas %.3g apart", k, ds / s);
        ck_assert(fabs(fbf_body_volume(lean) - fbf_body_volume(full)) <=
                  1e-12 * fbf_body_volume(full));
        ck_assert(fabs(fbf_body_volume(lean) - fbf_body_rest_volume(lean)) <=
                  1e-12 * fbf_body_rest_volume(lean));
        ck_assert(fabs(test_stats(lean).volume_error) <= 1e-12);
        ck_assert_msg(fabs(fbf_body_pressure(lean) - fbf_body_pressure(full)) <=
                          1e-12 * fmax(1.0, fabs(fbf_body_pressure(full))),
                      "frame %d: pressure %.17g vs %.17g", k, fbf_body_pressure(lean),
                      fbf_body_pressure(full));
        free(xa), free(xb), free(sa), free(sb);
        local += lean->frame.fold.count >= 0;
    }
    ck_assert_int_gt(local, 3); /* frames whose fold check took only the faces that moved */
    fbf_body_destroy(lean);
    fbf_body_destroy(full);
    fbf_mesh_free(&m);
}
END_TEST

/* The check on the faces at one vertex, moved through its neighbours (the others still):
 * it finds the triangle the whole check finds (the faces at the others cannot have turned). */
START_TEST(local_check_finds_inversion)
{
    fbf_mesh m;
    fbf_body *b;
    fbf__winding_changes changes;
    int *faces, *seen, count = 0, kk, v, d, whole, among;
    frame_mesh(0, &m);
    b = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 0.0);
    ck_assert_int_eq(drag(b, &m, 1, 0.0, 0.0), FBF_OK);
    lo_hi(&m, &(double){0.0}, &(double){0.0}, &v);
    v++; /* 1-based */
    for (d = 0; d < 3; d++)
        memcpy(b->start[d], d == 0 ? b->p.X : d == 1 ? b->p.Y : b->p.Z,
               ((size_t)b->N + 1) * sizeof(double));
    ck_assert_int_eq(fbf__body_geometry(b), FBF_OK);
    for (d = 0; d < 3; d++)
        memcpy(b->start_normals[d], d == 0 ? b->p.PerpendicularFaceX : d == 1 ?
               b->p.PerpendicularFaceY : b->p.PerpendicularFaceZ,
               ((size_t)b->p.NFaces + 1) * sizeof(double));
    b->p.X[v] += 0.5; /* the lowest vertex sideways across its ring */
    ck_assert_int_eq(fbf__body_geometry(b), FBF_OK);
    whole = fbf__first_inverted_face(&b->p, b->model->face_neighbours, b->rest,
                                     b->start_normals, b->start, b->now.winding,
                                     b->next_winding);
    ck_assert_int_gt(whole, 0);
    faces = calloc((size_t)b->p.NFaces + 1, sizeof *faces);
    seen = calloc((size_t)b->p.NFaces + 1, sizeof *seen);
    changes.at = calloc(3 * (size_t)b->p.NFaces, sizeof *changes.at);
    changes.to = calloc(3 * (size_t)b->p.NFaces, 1);
    for (kk = 1; kk <= b->p.NFacesSharingVertex[v]; kk++) {
        faces[count++] = b->p.Shared[v][kk];
        seen[b->p.Shared[v][kk]] = 1;
    }
    among = fbf__first_inverted_face_among(&b->p, b->model->face_neighbours, b->rest, b->start,
                                           b->now.winding, faces, count, seen, 1, &changes);
    ck_assert_int_eq(among, whole);
    free(faces), free(seen), free(changes.at), free(changes.to);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Jumps of the lowest vertex's force along x from the hung shape (and back), each larger by
 * 1.25: the first that turns a triangle at the vertex over fails in the frames' fold check (on
 * the faces that can have turned) as in the full check, with FBF_E_DIVERGED naming the same
 * triangle, and rolls the body back bit for bit: the body that failed and a twin that never
 * tried go on equal. */
START_TEST(frame_fold_caught)
{
    fbf_mesh m;
    fbf_body *lean, *full, *twin;
    int k, failed = 0;
    frame_mesh(0, &m);
    lean = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 10.0);
    full = frame_body(&m, 0, 10.0);
    twin = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 10.0);
    ck_assert_int_eq(drag(lean, &m, 0, 0.0, 0.0), FBF_OK);
    ck_assert_int_eq(drag(full, &m, 0, 0.0, 0.0), FBF_OK);
    ck_assert_int_eq(drag(twin, &m, 0, 0.0, 0.0), FBF_OK);
    for (k = 1; k <= 30 && !failed; k++) {
        const uint64_t before = fbf_body_state_hash(lean);
        const fbf_status a = drag(lean, &m, -k, 0.02, 0.0), b = drag(full, &m, -k, 0.02, 0.0);
        ck_assert_int_eq(a, b);
        if (a == FBF_OK) {
            ck_assert_int_eq(test_stats(lean).column_solves, 1);
            ck_assert_int_eq(drag(twin, &m, -k, 0.02, 0.0), FBF_OK);
            ck_assert_int_eq(drag(lean, &m, 0, 0.0, 0.0), FBF_OK); /* back */
            ck_assert_int_eq(drag(full, &m, 0, 0.0, 0.0), FBF_OK);
            ck_assert_int_eq(drag(twin, &m, 0, 0.0, 0.0), FBF_OK);
            continue;
        }
        failed = k;
        ck_assert_int_eq(a, FBF_E_DIVERGED);
        ck_assert_msg(strstr(fbf_body_last_error(lean), "inside out") != NULL, "jump %d: %s", k,
                      fbf_body_last_error(lean));
        ck_assert_str_eq(fbf_body_last_error(lean), fbf_body_last_error(full));
        ck_assert(fbf_body_state_hash(lean) == before);
    }
    ck_assert_int_gt(failed, 2);
    /* a smaller frame after the failure: the failed body and its twin agree bit for bit */
    ck_assert_int_eq(drag(lean, &m, 1 - failed, 0.02, 0.0), FBF_OK);
    ck_assert_int_eq(drag(twin, &m, 1 - failed, 0.02, 0.0), FBF_OK);
    ck_assert(fbf_body_state_hash(lean) == fbf_body_state_hash(twin));
    ck_assert(fbf_body_pressure(lean) == fbf_body_pressure(twin));
    fbf_body_destroy(lean);
    fbf_body_destroy(full);
    fbf_body_destroy(twin);
    fbf_mesh_free(&m);
}
END_TEST

/* The bound behind the fold check's skipped faces (body_frame.c, fold_slack): shapes R + sum_j
 * beta_j d_j at the start and the end of an increment, beta random up to reaches that put a
 * few faces in the checked prefix and many more: the check of the prefix (and its hinges)
 * answers as the whole check, and no winding outside it changes; so does the check of the
 * prefix's faces whose own weights pass the bound (what a frame checks). */
START_TEST(fold_slack_holds)
{
    fbf_mesh m;
    fbf_body *b;
    const fbf__frame_ref *r;
    fbf__winding_changes changes;
    int *faces, *seen, trial, F;
    unsigned seed = 7;
    frame_mesh(1, &m);
    b = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 0.0);
    ck_assert_int_eq(drag(b, &m, 1, 0.0, 0.0), FBF_OK);
    ck_assert_int_eq(drag(b, &m, 2, 0.01, -0.005), FBF_OK); /* a frame: a new reference */
    ck_assert(b->frame.live.valid && b->frame.live.frames == 1);
    r = &b->frame.ref[b->frame.live.cur];
    F = b->p.NFaces;
    faces = calloc((size_t)F + 1, sizeof *faces);
    seen = calloc((size_t)F + 1, sizeof *seen);
    changes.at = calloc(3 * (size_t)F, sizeof *changes.at);
    changes.to = calloc(3 * (size_t)F, 1);
    for (trial = 0; trial < 24; trial++) {
        double beta[2][FBF__FRAME_DIRECTIONS], reach = 0.0, target, each[FBF__FRAME_DIRECTIONS];
        double *pos[3] = {b->p.X, b->p.Y, b->p.Z};
        const double *col;
        int s, j, d, i, count = 0, whole, among, q;
        /* the reach that puts (trial % 6 + 1) * F / 64 faces in the prefix */
        target = 1.0 / r->order[(trial % 6 + 1) * F / 64].kappa;
        ck_assert_int_eq(fbf__columns_get(&b->columns, &b->sys, &b->allocator,
                                          b->frame.live.vertex, &col), FBF_OK);
        for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) {
            double most = 0.0;
            for (s = 0; s < 2; s++) {
                seed = seed * 1103515245u + 12345u;
                beta[s][j] = ((double)(seed >> 8) / (double)(1u << 24) - 0.5) * 2.0;
                most = fmax(most, fabs(beta[s][j]));
            }
            reach += most * r->scale[j];
            each[j] = most;
        }
        for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) each[j] *= target / reach;
        for (s = 0; s < 2; s++)
            for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) beta[s][j] *= target / reach;
        for (s = 0; s < 2; s++) /* start, then now */
            for (d = 0; d < 3; d++)
                for (i = 1; i <= b->N; i++) {
                    double x = r->x[d][i];
                    for (j = 0; j < FBF__FRAME_DIRECTIONS; j++)
                        x += beta[s][j] * (j < 3 ? col[(size_t)j * (b->p.n + 1) + i + d * b->N]
                                                 : b->sys.Z[d][i]);
                    (s == 0 ? b->start[d] : pos[d])[i] = x;
                }
        for (q = 0; q < F && r->order[q].kappa * target > 1.0; q++) {
            faces[count++] = r->order[q].face;
            seen[r->order[q].face] = trial + 1;
        }
        ck_assert_int_gt(count, 0);
        {
            double *keep[3] = {b->p.X, b->p.Y, b->p.Z};
            b->p.X = b->start[0], b->p.Y = b->start[1], b->p.Z = b->start[2];
            ck_assert_int_eq(fbf__body_geometry(b), FBF_OK);
            for (d = 0; d < 3; d++)
                memcpy(b->start_normals[d], d == 0 ? b->p.PerpendicularFaceX : d == 1 ?
                       b->p.PerpendicularFaceY : b->p.PerpendicularFaceZ,
                       ((size_t)F + 1) * sizeof(double));
            b->p.X = keep[0], b->p.Y = keep[1], b->p.Z = keep[2];
        }
        if (fbf__body_geometry(b) != FBF_OK) continue; /* a degenerate shape: no test */
        whole = fbf__first_inverted_face(&b->p, b->model->face_neighbours, b->rest,
                                         b->start_normals, b->start, b->now.winding,
                                         b->next_winding);
        among = fbf__first_inverted_face_among(&b->p, b->model->face_neighbours, b->rest,
                                               b->start, b->now.winding, faces, count, seen,
                                               trial + 1, &changes);
        ck_assert_msg(among == whole, "trial %d: %d faces, %d vs %d", trial, count, among,
                      whole);
        if (whole == 0) { /* the windings: those of the prefix's hinges only */
            for (q = 0; q < changes.count; q++)
                b->next_winding[changes.at[q]] = b->now.winding[changes.at[q]];
            ck_assert(memcmp(b->now.winding, b->next_winding, 3 * (size_t)F) == 0);
        }
        /* the prefix's faces whose own bound, sum_j reach_j G_j / eps (the weights), passes 1:
         * a frame's check (faces_to_check); the same answer, the same windings */
        for (q = 0, count = 0; q < F && r->order[q].kappa * target > 1.0; q++) {
            double sum = 0.0;
            for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) sum += each[j] * r->order[q].weight[j];
            if (sum <= 1.0) continue;
            faces[count++] = r->order[q].face;
            seen[r->order[q].face] = 100 + trial;
        }
        among = fbf__first_inverted_face_among(&b->p, b->model->face_neighbours, b->rest,
                                               b->start, b->now.winding, faces, count, seen,
                                               100 + trial, &changes);
        ck_assert_msg(among == whole, "trial %d, by weights: %d faces, %d vs %d", trial, count,
                      among, whole);
        if (whole == 0) {
            whole = fbf__first_inverted_face(&b->p, b->model->face_neighbours, b->rest,
                                             b->start_normals, b->start, b->now.winding,
                                             b->next_winding);
            for (q = 0; q < changes.count; q++)
                b->next_winding[changes.at[q]] = b->now.winding[changes.at[q]];
            ck_assert(memcmp(b->now.winding, b->next_winding, 3 * (size_t)F) == 0);
        }
    }
    free(faces), free(seen), free(changes.at), free(changes.to);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* ---------------------------------------------------------------------------------------------
 * Cached read-outs.
 */

/* The cached reactions equal a fresh computation bit for bit, and a second read the first. */
static void reactions_fresh(fbf_body *b)
{
    const size_t n = 3 * (size_t)b->N;
    double *a = malloc(n * sizeof *a), *c = malloc(n * sizeof *c), *fresh = malloc(n * sizeof *fresh);
    ck_assert_int_eq(fbf_body_get_reactions(b, a), FBF_OK);
    ck_assert_int_eq(fbf_body_get_reactions(b, c), FBF_OK);
    ck_assert(memcmp(a, c, n * sizeof *a) == 0);
    ck_assert_int_eq(fbf__reactions_linear(fbf__body_ctx(b), fresh), FBF_OK);
    ck_assert(memcmp(a, fresh, n * sizeof *a) == 0);
    free(a), free(c), free(fresh);
}

START_TEST(cached_reactions_fresh)
{
    fbf_mesh m;
    fbf_body *b;
    double lo, hi, f[3] = {0.0, 0.0, 0.0};
    int low, k;
    frame_mesh(1, &m);
    lo_hi(&m, &lo, &hi, &low);
    b = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 0.0);
    reactions_fresh(b);
    for (k = 1; k <= 3; k++) {
        ck_assert_int_eq(drag(b, &m, k, 0.01, -0.005), FBF_OK);
        reactions_fresh(b);
    }
    ck_assert_int_eq(fbf_body_fix(b, low, FBF_AXIS_ALL), FBF_OK); /* a fix: its reaction */
    reactions_fresh(b);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
    reactions_fresh(b);
    ck_assert_int_eq(fbf_body_fix(b, low, 0), FBF_OK);
    reactions_fresh(b);
    f[2] = -1e3 * (hi - lo); /* tears the vertex away: a failed step */
    ck_assert_int_eq(fbf_body_set_force(b, low, f), FBF_OK);
    ck_assert_int_eq(fbf_body_step(b, 1), FBF_E_DIVERGED);
    reactions_fresh(b);
    ck_assert_int_eq(fbf_body_reset(b), FBF_OK);
    reactions_fresh(b);
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

/* Everything a step changes of b equals c's bit for bit: the hashed state (shape, pressure,
 * applied loads), the reactions, the windings, the frames' coefficients. */
static void same_bits(fbf_body *b, fbf_body *c)
{
    const size_t n = 3 * (size_t)b->N;
    double *rb = malloc(n * sizeof *rb), *rc = malloc(n * sizeof *rc);
    ck_assert(fbf_body_state_hash(b) == fbf_body_state_hash(c));
    ck_assert(memcmp(&b->now.pressure, &c->now.pressure, sizeof b->now.pressure) == 0);
    ck_assert_int_eq(fbf_body_get_reactions(b, rb), FBF_OK);
    ck_assert_int_eq(fbf_body_get_reactions(c, rc), FBF_OK);
    ck_assert(memcmp(rb, rc, n * sizeof *rb) == 0);
    ck_assert(memcmp(b->now.reaction_loads, c->now.reaction_loads, n * sizeof(double)) == 0);
    ck_assert(memcmp(b->now.winding, c->now.winding, 3 * (size_t)b->p.NFaces) == 0);
    ck_assert(memcmp(b->frame.live.beta, c->frame.live.beta, sizeof b->frame.live.beta) == 0);
    free(rb), free(rc);
}

/* A lean step (src/body_step.c: no snapshot, p's axes traded with the start) against the
 * ordinary step taking the same frame (force_pending unknown sends it there): equal bit for
 * bit after every frame, the reactions too, with the dragged vertex fixed along z (its z load
 * goes to its support: the one reaction sum a lean step adds to), over enough frames to make
 * new references (FRAME_LIMIT) and fold orders. */
START_TEST(lean_equals_ordinary)
{
    fbf_mesh m;
    fbf_body *lean, *ordinary;
    double lo, hi;
    int low, k;
    frame_mesh(1, &m);
    lo_hi(&m, &lo, &hi, &low);
    lean = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 0.0);
    ordinary = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 0.0);
    ck_assert_int_eq(fbf_body_fix(lean, low, FBF_AXIS_Z), FBF_OK);
    ck_assert_int_eq(fbf_body_fix(ordinary, low, FBF_AXIS_Z), FBF_OK);
    for (k = 1; k <= 300; k++) {
        const double *start = lean->start[0];
        const int j = k % 40 < 20 ? k % 40 : 40 - k % 40; /* back and forth */
        ordinary->force_pending = FBF__FORCES_ANY;
        ck_assert_int_eq(drag(lean, &m, j + 1, 0.002, -0.002), FBF_OK);
        ck_assert_int_eq(drag(ordinary, &m, j + 1, 0.002, -0.002), FBF_OK);
        if (k > 1) ck_assert(lean->p.X == start); /* it was lean: the axes traded */
        ck_assert_int_eq(test_stats(lean).column_solves, test_stats(ordinary).column_solves);
        ck_assert_int_eq(test_stats(lean).increments, 1);
        same_bits(lean, ordinary);
        if (k % 50 == 0) reactions_fresh(lean); /* the cached read-out: the uncached sum */
    }
    reactions_fresh(lean);
    fbf_body_destroy(lean);
    fbf_body_destroy(ordinary);
    fbf_mesh_free(&m);
}
END_TEST

/* A lean step that fails (a triangle turned, or the vertex ran away) leaves the body bit for
 * bit as it was: the shape back in its buffers, the frames' coefficients, the applied force,
 * the reactions; and it then goes on as a twin that never tried. */
START_TEST(lean_failure_rolls_back)
{
    fbf_mesh m;
    fbf_body *b, *twin;
    int k, failed = 0;
    frame_mesh(0, &m);
    b = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 0.0);
    twin = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 0.0);
    ck_assert_int_eq(drag(b, &m, 1, 0.01, 0.0), FBF_OK);
    ck_assert_int_eq(drag(twin, &m, 1, 0.01, 0.0), FBF_OK);
    ck_assert_int_eq(drag(b, &m, 2, 0.01, 0.0), FBF_OK); /* a frame since the reference */
    ck_assert_int_eq(drag(twin, &m, 2, 0.01, 0.0), FBF_OK);
    for (k = 1; k <= 40 && !failed; k++) {
        double *x0[3] = {b->p.X, b->p.Y, b->p.Z}, *s0 = b->start[0];
        const fbf__frame_live live = b->frame.live;
        const fbf_status st = drag(b, &m, -4 * k, 0.05, 0.0);
        if (st == FBF_OK) {
            ck_assert_int_eq(drag(b, &m, 2, 0.01, 0.0), FBF_OK); /* back */
            continue;
        }
        failed = k;
        ck_assert_int_eq(st, FBF_E_DIVERGED);
        ck_assert(b->p.X == x0[0] && b->p.Y == x0[1] && b->p.Z == x0[2] && b->start[0] == s0);
        ck_assert(b->frame.live.cur == live.cur && b->frame.live.frames == live.frames);
        ck_assert(memcmp(b->frame.live.beta, live.beta, sizeof live.beta) == 0);
    }
    ck_assert_int_gt(failed, 0);
    /* the twin took the same successful frames (each undone by the frame back) */
    for (k = 1; k < failed; k++) {
        ck_assert_int_eq(drag(twin, &m, -4 * k, 0.05, 0.0), FBF_OK);
        ck_assert_int_eq(drag(twin, &m, 2, 0.01, 0.0), FBF_OK);
    }
    ck_assert_int_eq(drag(twin, &m, 2, 0.01, 0.0), FBF_OK); /* b's target is back at 2 next */
    ck_assert_int_eq(drag(b, &m, 2, 0.01, 0.0), FBF_OK);
    same_bits(b, twin);
    for (k = 3; k <= 6; k++) {
        ck_assert_int_eq(drag(b, &m, k, 0.01, 0.0), FBF_OK);
        ck_assert_int_eq(drag(twin, &m, k, 0.01, 0.0), FBF_OK);
        same_bits(b, twin);
    }
    fbf_body_destroy(b);
    fbf_body_destroy(twin);
    fbf_mesh_free(&m);
}
END_TEST

/* A grab's force read twice is the same, and equal to a clone's first (fresh) read. */
START_TEST(cached_grab_force)
{
    fbf_mesh m;
    fbf_body *b, *c;
    double lo, hi, p[3], a[3], again[3], fresh[3], move[3] = {0.0, 0.0, 0.0};
    int low, id, k;
    frame_mesh(1, &m);
    lo_hi(&m, &lo, &hi, &low);
    b = frame_body(&m, FBF_DEFAULT_COLUMN_CACHE_BYTES, 0.0);
    ck_assert_int_eq(drag(b, &m, 1, 0.0, 0.0), FBF_OK);
    for (k = 0; k < 3; k++) p[k] = m.positions[3 * low + k];
    ck_assert_int_eq(fbf_body_grab(b, p, 0.1 * (hi - lo), &id), FBF_OK);
    for (k = 1; k <= 3; k++) {
        move[0] = 0.01 * k * (hi - lo);
        ck_assert_int_eq(fbf_body_move_grab(b, id, move), FBF_OK);
        ck_assert_int_eq(fbf_body_step(b, 1), FBF_OK);
        ck_assert_int_eq(fbf_body_get_grab_force(b, id, a), FBF_OK);
        ck_assert_int_eq(fbf_body_get_grab_force(b, id, again), FBF_OK);
        ck_assert(memcmp(a, again, sizeof a) == 0);
        ck_assert_int_eq(fbf_body_clone(b, &c), FBF_OK);
        ck_assert_int_eq(fbf_body_get_grab_force(c, id, fresh), FBF_OK);
        ck_assert(memcmp(a, fresh, sizeof a) == 0);
        fbf_body_destroy(c);
    }
    fbf_body_destroy(b);
    fbf_mesh_free(&m);
}
END_TEST

Suite *frames_suite(void)
{
    Suite *s = suite_create("frames");
    TCase *t = tcase_create("frames");
    tcase_set_timeout(t, 120);
    tcase_add_loop_test(t, frames_equal_full_path, 0, 2);
    tcase_add_test(t, frame_fold_caught);
    tcase_add_test(t, local_check_finds_inversion);
    tcase_add_test(t, fold_slack_holds);
    suite_add_tcase(s, t);
    t = tcase_create("readouts");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, cached_reactions_fresh);
    tcase_add_test(t, cached_grab_force);
    suite_add_tcase(s, t);
    t = tcase_create("lean");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, lean_equals_ordinary);
    tcase_add_test(t, lean_failure_rolls_back);
    suite_add_tcase(s, t);
    return s;
}
