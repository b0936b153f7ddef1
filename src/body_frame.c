/* Lean drag frames (src/frame.h): the positions, the exact volume and the fold check of a
 * linear-mode increment loaded on one vertex, at the cost of a few O(N) streams. */
#include "body.h"

#include "step_checks.h"
#include "vec3.h"
#include "volume.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define FBF__PI 3.14159265358979323846

/* Frames before a new reference: the volume polynomial's rounding is bounded from the
 * reference's magnitudes, which drift from the shape's as it moves. */
enum { FRAME_LIMIT = 256 };
/* Faces that can have turned beyond F / FOLD_SHARE: the fold check takes every face and the
 * next frame makes a new reference (the local check would cost as much). */
enum { FOLD_SHARE = 8 };

int fbf__frame_possible(const fbf_body *b)
{
    return b->mode == FBF_MODE_LINEAR && b->stepping != FBF_STEPPING_EULER && !b->tools_used &&
           !b->now.contact_force && b->volume == FBF_VOLUME_EXACT && !b->recull &&
           b->constraints.m == 0;
}

static fbf_status alloc_axes(fbf_body *b, double *x[3])
{
    int d;
    for (d = 0; d < 3; d++)
        if (!x[d] && !(x[d] = fbf__calloc(&b->allocator, (size_t)b->N + 1, sizeof(double))))
            return FBF_E_NOMEM;
    return FBF_OK;
}

static fbf_status alloc_fold(fbf_body *b)
{
    fbf__frame_fold *f = &b->frame.fold;
    const size_t F = (size_t)b->p.NFaces + 1;
    if (!f->face_seen) f->face_seen = fbf__calloc(&b->allocator, F, sizeof *f->face_seen);
    if (!f->faces) f->faces = fbf__calloc(&b->allocator, F, sizeof *f->faces);
    if (!f->changes.at) f->changes.at = fbf__calloc(&b->allocator, 3 * F, sizeof(int));
    if (!f->changes.to) f->changes.to = fbf__calloc(&b->allocator, 3 * F, 1);
    return f->face_seen && f->faces && f->changes.at && f->changes.to ? FBF_OK : FBF_E_NOMEM;
}

/* A reference buffer's fold arrays (and the frames' scratch). */
static fbf_status alloc_ref(fbf_body *b, fbf__frame_ref *r)
{
    fbf_status st = FBF_OK;
    if (!r->order &&
        !(r->order = fbf__calloc(&b->allocator, (size_t)b->p.NFaces, sizeof *r->order)))
        st = FBF_E_NOMEM;
    if (st == FBF_OK && !r->spread &&
        !(r->spread = fbf__calloc(&b->allocator, FBF__FRAME_DIRECTIONS * (size_t)b->p.NFaces,
                                  sizeof *r->spread)))
        st = FBF_E_NOMEM;
    return st == FBF_OK ? alloc_fold(b) : st;
}

void fbf__frame_free(fbf_body *b)
{
    fbf__frame_fold *f = &b->frame.fold;
    int d, r;
    for (r = 0; r < 2; r++) {
        for (d = 0; d < 3; d++) fbf__free(&b->allocator, b->frame.ref[r].x[d]);
        fbf__free(&b->allocator, b->frame.ref[r].order);
        fbf__free(&b->allocator, b->frame.ref[r].spread);
    }
    fbf__free(&b->allocator, f->face_seen);
    fbf__free(&b->allocator, f->faces);
    fbf__free(&b->allocator, f->changes.at);
    fbf__free(&b->allocator, f->changes.to);
    memset(&b->frame, 0, sizeof b->frame);
}

void fbf__frame_forget(fbf_body *b) { b->frame.live.valid = 0; }

fbf_status fbf__frame_copy(fbf_body *to, const fbf_body *from)
{
    const fbf__frame_ref *r = &from->frame.ref[from->frame.live.cur];
    fbf__frame_ref *c = &to->frame.ref[from->frame.live.cur];
    fbf_status st;
    int d;
    if (!from->frame.live.valid) return FBF_OK;
    /* what the frames' bits depend on; the fold's arrays are made at the copy's first frame
     * (they only choose the faces to check), so a copy costs 3 N doubles */
    if ((st = alloc_axes(to, c->x)) != FBF_OK) return st;
    for (d = 0; d < 3; d++) memcpy(c->x[d], r->x[d], ((size_t)from->N + 1) * sizeof(double));
    c->spread_made = 0;
    memcpy(c->A, r->A, sizeof r->A);
    memcpy(c->B, r->B, sizeof r->B);
    memcpy(c->C, r->C, sizeof r->C);
    memcpy(c->A_mag, r->A_mag, sizeof r->A_mag);
    memcpy(c->B_mag, r->B_mag, sizeof r->B_mag);
    memcpy(c->C_mag, r->C_mag, sizeof r->C_mag);
    c->V0 = r->V0;
    c->V0_mag = r->V0_mag;
    c->floor = r->floor;
    to->frame.live = from->frame.live;
    to->frame.live.renew_fold = 1;
    return FBF_OK;
}

fbf_status fbf__body_fresh_geometry(fbf_body *b)
{
    return b->frame.stale_geometry ? fbf__body_geometry(b) : FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * The volume as a cubic polynomial about the reference (frame.h).
 */

/* The directions' displacements of vertex i: the columns of the dragged vertex, then Z. */
typedef struct directions {
    const double *col; /* its 3 (n + 1) doubles */
    double *const *Z;
    int N, len;
} directions;

static void direction_at(const directions *w, int j, int i, double out[3])
{
    int d;
    for (d = 0; d < 3; d++)
        out[d] = j < 3 ? w->col[(size_t)j * w->len + i + d * w->N] : w->Z[d][i];
}

/* One face's terms of the polynomial (frame.h), q[c] its corners about vertex 1, D[j][c] the
 * directions at them. */
static void face_terms(fbf__frame_ref *r, double q[3][3], double D[][3][3])
{
    enum { M = FBF__FRAME_DIRECTIONS };
    double q12[3], X1[M][3], X2[M][3], X12[M][M][3], t;
    int j, l, m, d;
    fbf__vec3_cross(q[1], q[2], q12);
    t = fbf__vec3_dot(q[0], q12);
    r->V0 += t, r->V0_mag += fabs(t);
    for (j = 0; j < M; j++) {
        fbf__vec3_cross(D[j][1], q[2], X1[j]);
        fbf__vec3_cross(q[1], D[j][2], X2[j]);
        for (l = 0; l < M; l++) fbf__vec3_cross(D[j][1], D[l][2], X12[j][l]);
    }
    for (j = 0; j < M; j++) {
        double s[3];
        for (d = 0; d < 3; d++) s[d] = X1[j][d] + X2[j][d];
        t = fbf__vec3_dot(D[j][0], q12) + fbf__vec3_dot(q[0], s);
        r->A[j] += t, r->A_mag[j] += fabs(t);
        for (l = 0; l < M; l++) {
            for (d = 0; d < 3; d++) s[d] = X1[l][d] + X2[l][d];
            t = fbf__vec3_dot(D[j][0], s) + fbf__vec3_dot(q[0], X12[j][l]);
            r->B[j][l] += t, r->B_mag[j][l] += fabs(t);
            for (m = 0; m < M; m++) {
                t = fbf__vec3_dot(D[j][0], X12[l][m]);
                r->C[j][l][m] += t, r->C_mag[j][l][m] += fabs(t);
            }
        }
    }
}

/* The reference r = the increment's start (b->start: a lean step's p holds no shape yet), its
 * polynomial along w. */
static void make_reference(fbf_body *b, fbf__frame_ref *r, const directions *w)
{
    const fbf_paper *p = &b->p;
    const double *s[3] = {b->start[0], b->start[1], b->start[2]};
    double largest = 0.0, area = 0.0;
    int k, c, j, d, i;
    for (d = 0; d < 3; d++) memcpy(r->x[d], s[d], ((size_t)b->N + 1) * sizeof(double));
    r->V0 = 0.0;
    memset(r->A, 0, sizeof r->A), memset(r->B, 0, sizeof r->B), memset(r->C, 0, sizeof r->C);
    r->V0_mag = 0.0;
    memset(r->A_mag, 0, sizeof r->A_mag), memset(r->B_mag, 0, sizeof r->B_mag);
    memset(r->C_mag, 0, sizeof r->C_mag);
    for (k = 1; k <= p->NFaces; k++) {
        double q[3][3], D[FBF__FRAME_DIRECTIONS][3][3], e1[3], e2[3], A[3];
        for (c = 0; c < 3; c++) {
            const int v = p->V[c + 1][k];
            for (d = 0; d < 3; d++) q[c][d] = s[d][v] - s[d][1];
            for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) direction_at(w, j, v, D[j][c]);
        }
        face_terms(r, q, D);
        fbf__vec3_sub(q[1], q[0], e1);
        fbf__vec3_sub(q[2], q[0], e2);
        fbf__vec3_cross(e1, e2, A);
        area += 0.5 * (fabs(A[0]) + fabs(A[1]) + fabs(A[2]));
    }
    for (d = 0; d < 3; d++)
        for (i = 1; i <= b->N; i++) largest = fmax(largest, fabs(s[d][i]));
    r->floor = 4.0 * DBL_EPSILON * largest * area; /* as src/volume.c's rounding_volume */
}

/* 6 V(beta + c e_z) = cf[0] + cf[1] c + cf[2] c^2 + cf[3] c^3, z the last direction. */
static void cubic_along_z(const fbf__frame_ref *r, const double *u, double cf[4])
{
    enum { M = FBF__FRAME_DIRECTIONS, z = FBF__FRAME_DIRECTIONS - 1 };
    int j, l, m;
    cf[0] = r->V0;
    cf[1] = r->A[z];
    cf[2] = r->B[z][z];
    cf[3] = r->C[z][z][z];
    for (j = 0; j < M; j++) {
        cf[0] += r->A[j] * u[j];
        cf[1] += (r->B[z][j] + r->B[j][z]) * u[j];
        cf[2] += (r->C[z][z][j] + r->C[z][j][z] + r->C[j][z][z]) * u[j];
        for (l = 0; l < M; l++) {
            cf[0] += r->B[j][l] * u[j] * u[l];
            cf[1] += (r->C[z][j][l] + r->C[j][z][l] + r->C[j][l][z]) * u[j] * u[l];
            for (m = 0; m < M; m++) cf[0] += r->C[j][l][m] * u[j] * u[l] * u[m];
        }
    }
    for (j = 0; j < 4; j++) cf[j] /= 6.0;
}

/* A bound on the rounding of the polynomial's value at u: the sums of its coefficients' face
 * terms in absolute value, weighted as the coefficients are (src/volume.c, cubic_rounding). */
static double rounding_at(const fbf__frame_ref *r, const double *u)
{
    enum { M = FBF__FRAME_DIRECTIONS };
    double sum = r->V0_mag;
    int j, l, m;
    for (j = 0; j < M; j++) {
        sum += r->A_mag[j] * fabs(u[j]);
        for (l = 0; l < M; l++) {
            sum += r->B_mag[j][l] * fabs(u[j] * u[l]);
            for (m = 0; m < M; m++) sum += r->C_mag[j][l][m] * fabs(u[j] * u[l] * u[m]);
        }
    }
    return 16.0 * DBL_EPSILON * sum / 6.0;
}

/* The c nearest 0 with the cubic's value goal (Newton from 0, the slope positive), as
 * src/volume.c's cubic_step; FBF_E_DIVERGED when the slope is not positive at the start. */
static fbf_status newton_along_z(fbf_body *b, const double cf[4], double goal, double *c,
                                 double *reached)
{
    double f = cf[0] - goal;
    int it;
    *c = 0.0;
    if (!(cf[1] > 0.0))
        return fbf__body_fail(b, FBF_E_DIVERGED, "the volume is lost: at V/V_target = %.6g a "
                              "pressure increase no longer increases it (the shape folded); "
                              "take more increments or set a tolerance", cf[0] / goal);
    for (it = 0; it < 50 && f != 0.0; it++) {
        const double slope = cf[1] + *c * (2.0 * cf[2] + 3.0 * *c * cf[3]);
        double next;
        if (!(slope > 0.0)) break;
        next = *c - f / slope;
        if (next == *c) break;
        *c = next;
        f = cf[0] + *c * (cf[1] + *c * (cf[2] + *c * cf[3])) - goal;
    }
    *reached = f + goal;
    return FBF_OK;
}

/* beta after this frame's loads f[3] and volume change dV, on the exact volume goal: the
 * volume Newton on the polynomial. *ok 0 when its rounding is above the tolerance. */
static fbf_status solve_beta(fbf_body *b, const fbf__frame_ref *r, const double f[3], double dV,
                             double goal, double beta[4], int *ok)
{
    double cf[4], c = 0.0, reached = goal;
    fbf_status st;
    int j;
    for (j = 0; j < 3; j++) beta[j] += f[j];
    beta[3] += dV / b->sys.SZ; /* the volume row's response: Z / SZ (src/body_step.c) */
    cubic_along_z(r, beta, cf);
    if ((st = newton_along_z(b, cf, goal, &c, &reached)) != FBF_OK) return st;
    beta[3] += c;
    b->vol.known = reached;
    b->now.stats.volume_iterations += c != 0.0;
    *ok = fabs(reached - goal) + rounding_at(r, beta) <=
          fmax(0.25 * FBF__VOLUME_TOLERANCE * goal, r->floor);
    return FBF_OK;
}

/* ---------------------------------------------------------------------------------------------
 * The fold check's slack (docs/method.md, "What ends a step"; src/step_checks.h). The check
 * fails a face that turned over within the increment (its area vector at 90 degrees or more
 * from its start's) or a hinge whose bending angle crossed 180 degrees (its sine changing sign
 * with its cosine negative). Take the reference shape R, where face f has area vector A (|A|
 * twice its area), its corner p0 opposite its longest edge, l1 + l2 the other two edges'
 * lengths, and alpha_fj the angle between its normal and that of the face j across each edge.
 * Let the displacements since R of f's corners differ by at most eps along each edge. The edges
 * from p0 change by at most eps, so the area vector by |A' - A| <= eps (l1 + l2) + eps^2;
 * while that is at most sin(psi) |A|, A' lies in the ball of that radius about A and turns by
 * at most psi. With
 *   psi_f = 0.9 min(pi/4, min_j cos(alpha_fj) / 2)   (0 when a hinge of f has wound, or
 *                                                    alpha_fj >= pi/2),
 * at most 0.9 min(pi/4, (pi/2 - alpha_fj) / 2) (cos a = sin(pi/2 - a) <= pi/2 - a), and eps_f
 * the eps of equality with 2 psi_f / pi <= sin(psi_f) in place of the sine, a face whose
 * corners' displacements differ by at most eps_f, at the increment's start and at its end,
 * turns by less than 2 psi_f < 90 degrees between them (no flip), and two such faces across an
 * edge keep their normals' angle below alpha + psi_f + psi_j < 90 degrees at both ends: the bending angle's cosine stays positive, so it cannot cross
 * 180 degrees and the winding stays (src/step_checks.c, wind). Only differences count: a rigid
 * translation turns nothing.
 *
 * A frame's shape is R + sum_j beta_j d_j, so the corners' differences along an edge are at
 * most sum_j |beta_j| G_j(f), G_j(f) the largest difference of d_j along f's edges. With
 * R the fold order's shape (beta_R there), reach_j = max |beta_j - beta_R,j| over the frames
 * since and kappa_f = max_j (G_j(f) / c_j) / eps_f (c_j scales the directions: the largest
 * G_j), face f needs the check only while kappa_f sum_j reach_j c_j > 1: the faces sorted by
 * kappa once per fold order, a frame checks a prefix of them (and the hinges across their
 * edges). G_j depends on the directions only (kept with the reference); a frame whose prefix
 * would pass F / FOLD_SHARE takes the whole check, and the next makes a new fold order at its
 * start shape. eps_f is halved against the rounding of these sums. */
static double fold_slack(double *const x[3], const fbf_paper *p, double *const area[3], int k,
                         const int *neighbours, const signed char *winding)
{
    double A[3], c[3][3], len[3], L, psi = 0.25 * FBF__PI, a, an;
    int e, d, longest = 0;
    for (e = 0; e < 3; e++)
        for (d = 0; d < 3; d++) c[e][d] = x[d][p->V[e + 1][k]];
    for (e = 0; e < 3; e++) {
        double u[3];
        fbf__vec3_sub(c[(e + 1) % 3], c[e], u);
        len[e] = fbf__vec3_norm(u);
        if (len[e] > len[longest]) longest = e;
    }
    L = len[0] + len[1] + len[2] - len[longest];
    for (d = 0; d < 3; d++) A[d] = area[d][k];
    an = fbf__vec3_norm(A);
    a = 2.0 * an; /* |A| of the bound: area vectors here are half of it */
    for (e = 0; e < 3; e++) {
        const int j = neighbours[3 * (k - 1) + e] + 1;
        double Aj[3], cosine;
        for (d = 0; d < 3; d++) Aj[d] = area[d][j];
        cosine = fbf__vec3_dot(A, Aj) / (an * fbf__vec3_norm(Aj));
        if (winding[3 * (k - 1) + e] != 0 || !(cosine > 0.0)) return 0.0;
        if (0.5 * cosine < psi) psi = 0.5 * cosine;
    }
    return 0.5 * 0.5 * (sqrt(L * L + 4.0 * (2.0 / FBF__PI) * 0.9 * psi * a) - L);
}

/* The largest difference of direction j along face k's edges. */
static double spread(const fbf_paper *p, const directions *w, int j, int k)
{
    double worst = 0.0, u[3][3];
    int e;
    for (e = 0; e < 3; e++) direction_at(w, j, p->V[e + 1][k], u[e]);
    for (e = 0; e < 3; e++) {
        double g[3];
        fbf__vec3_sub(u[(e + 1) % 3], u[e], g);
        worst = fmax(worst, fbf__vec3_norm(g));
    }
    return worst;
}

static int by_kappa(const void *a, const void *b)
{
    const fbf__face_kappa *p = a, *q = b;
    if (p->kappa != q->kappa) return p->kappa > q->kappa ? -1 : 1;
    return (p->face > q->face) - (p->face < q->face);
}

/* The directions' spreads per face, scaled, and their largest components (once per reference:
 * they do not depend on the shape). */
static void make_spreads(fbf_body *b, fbf__frame_ref *r, const directions *w)
{
    const fbf_paper *p = &b->p;
    const int F = p->NFaces;
    int k, j, i;
    for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) {
        r->scale[j] = r->largest[j] = 0.0;
        for (k = 1; k <= F; k++) {
            const double g = spread(p, w, j, k);
            r->spread[FBF__FRAME_DIRECTIONS * (k - 1) + j] = g;
            if (g > r->scale[j]) r->scale[j] = g;
        }
        for (i = 1; i <= b->N; i++) {
            double u[3], n;
            direction_at(w, j, i, u);
            n = fbf__vec3_norm(u);
            if (!(n <= r->largest[j])) r->largest[j] = n; /* NaN stays: the move is measured */
        }
        if (!(r->scale[j] > 0.0)) r->scale[j] = 1.0; /* a direction that moves no face */
        for (k = 0; k < F; k++) r->spread[FBF__FRAME_DIRECTIONS * k + j] /= r->scale[j];
    }
}

/* The fold order of the increment's start shape (b->start; area vectors through
 * b->start_normals, free in a frame). */
static void make_fold_order(fbf_body *b, fbf__frame_ref *r)
{
    const fbf_paper *p = &b->p;
    double *const pos[3] = {b->start[0], b->start[1], b->start[2]};
    const int F = p->NFaces;
    int k, d, c, j;
    for (k = 1; k <= F; k++) {
        double corner[3][3], A[3];
        for (c = 0; c < 3; c++)
            for (d = 0; d < 3; d++) corner[c][d] = pos[d][p->V[c + 1][k]];
        fbf__triangle_area_vector(corner[0], corner[1], corner[2], A);
        for (d = 0; d < 3; d++) b->start_normals[d][k] = A[d];
    }
    for (k = 1; k <= F; k++) {
        const double eps = fold_slack(pos, p, b->start_normals, k, b->model->face_neighbours,
                                      b->now.winding);
        const double *g = r->spread + FBF__FRAME_DIRECTIONS * (k - 1);
        double most = 0.0;
        for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) most = g[j] > most ? g[j] : most;
        r->order[k - 1].face = k;
        r->order[k - 1].kappa = most == 0.0 ? 0.0 : eps > 0.0 ? most / eps : INFINITY;
        for (j = 0; j < FBF__FRAME_DIRECTIONS; j++)
            r->order[k - 1].weight[j] = eps > 0.0 ? g[j] * r->scale[j] / eps : INFINITY;
    }
    qsort(r->order, (size_t)F, sizeof *r->order, by_kappa);
}

/* ---------------------------------------------------------------------------------------------
 * The frame.
 */

/* p's positions = the reference + sum beta_j d_j. */
static void place(fbf_body *b, const fbf__frame_ref *r, const directions *w, const double *beta)
{
    double *s[3] = {b->p.X, b->p.Y, b->p.Z};
    const int N = b->N;
    int d, i;
    for (d = 0; d < 3; d++) {
        const double *restrict c0 = w->col + d * N, *restrict c1 = c0 + w->len,
                               *restrict c2 = c1 + w->len, *restrict z = w->Z[d],
                               *restrict x = r->x[d];
        double *restrict out = s[d];
        for (i = 1; i <= N; i++)
            out[i] = x[i] + beta[0] * c0[i] + beta[1] * c1[i] + beta[2] * c2[i] + beta[3] * z[i];
    }
}

/* How far the frame moved a vertex from the increment's start: at most sum_j |beta_j - was_j|
 * times the largest |d_j|, which when within max_move is all the check needs; else measured
 * (the vertex in *v). *finite 0 when a position is not. */
static double frame_move(fbf_body *b, const fbf__frame_ref *r, const double *beta,
                         const double *was, int *v, int *finite)
{
    double bound = 0.0, moved;
    int j, d;
    *v = 1;
    *finite = 1;
    for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) bound += fabs(beta[j] - was[j]) * r->largest[j];
    if (bound <= b->max_move) return bound;
    *v = fbf__furthest_moved(&b->p, b->start, &moved);
    for (d = 0; d < 3; d++) {
        const double *s = d == 0 ? b->p.X : d == 1 ? b->p.Y : b->p.Z;
        if (!fbf__is_finite(s[*v])) *finite = 0;
    }
    if (!fbf__is_finite(moved)) *finite = 0;
    return moved;
}

/* A new reference in the buffer the step's snapshot does not point to: the start shape. */
static fbf_status renew(fbf_body *b, fbf__frame_live *L, int vertex, const directions *w)
{
    fbf_status st;
    L->cur = b->frame.saved.valid ? 1 - b->frame.saved.cur : 0;
    if ((st = alloc_axes(b, b->frame.ref[L->cur].x)) != FBF_OK) return st;
    make_reference(b, &b->frame.ref[L->cur], w);
    b->frame.ref[L->cur].spread_made = 0;
    L->valid = 1, L->vertex = vertex, L->generation = b->sys.generation;
    L->frames = 0;
    L->renew_fold = 1;
    L->pressure = b->now.pressure;
    memset(L->beta, 0, sizeof L->beta);
    return FBF_OK;
}

/* L->beta after the frame's loads, on a new reference when the one in hand is not of them or
 * its polynomial's rounding would pass the tolerance. */
static fbf_status frame_beta(fbf_body *b, fbf__frame_live *L, int vertex, const directions *w,
                             const double f[3], double dV, double goal)
{
    fbf_status st;
    int ok = 0, attempt;
    for (attempt = 0; !ok; attempt++) {
        double beta[FBF__FRAME_DIRECTIONS];
        if (attempt > 1)
            return fbf__body_fail(b, FBF_E_DIVERGED, "the volume Newton did not converge in a "
                                  "drag frame; take more increments");
        if ((attempt > 0 || !L->valid || L->vertex != vertex ||
             L->generation != b->sys.generation || L->frames >= FRAME_LIMIT) &&
            (st = renew(b, L, vertex, w)) != FBF_OK)
            return st;
        memcpy(beta, L->beta, sizeof beta);
        if ((st = solve_beta(b, &b->frame.ref[L->cur], f, dV, goal, beta, &ok)) != FBF_OK)
            return st;
        if (ok) memcpy(L->beta, beta, sizeof beta);
    }
    return FBF_OK;
}

fbf_status fbf__frame_take(fbf_body *b, int vertex, const double f[3], double dV, double goal,
                           int *far, double *moved)
{
    fbf__frame_live L = b->frame.live;
    double was[FBF__FRAME_DIRECTIONS];
    const fbf__frame_ref *r;
    directions w;
    fbf_status st;
    int finite, j;
    w.Z = b->sys.Z, w.N = b->N, w.len = b->p.n + 1;
    if ((st = fbf__columns_get(&b->columns, &b->sys, &b->allocator, vertex, &w.col)) != FBF_OK)
        return st;
    b->now.stats.column_solves++;
    if ((st = frame_beta(b, &L, vertex, &w, f, dV, goal)) != FBF_OK) return st;
    r = &b->frame.ref[L.cur];
    if (!r->spread_made) {
        if ((st = alloc_ref(b, &b->frame.ref[L.cur])) != FBF_OK) return st;
        make_spreads(b, &b->frame.ref[L.cur], &w);
        b->frame.ref[L.cur].spread_made = 1;
    }
    /* where the increment started: the reference when it is new */
    for (j = 0; j < FBF__FRAME_DIRECTIONS; j++)
        was[j] = L.frames == 0 ? 0.0 : b->frame.live.beta[j];
    if (L.renew_fold) { /* of the start shape */
        make_fold_order(b, &b->frame.ref[L.cur]);
        memcpy(L.fold_beta, was, sizeof was);
        memset(L.reach, 0, sizeof L.reach);
        L.renew_fold = 0;
    }
    for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) {
        const double moved = fabs(L.beta[j] - L.fold_beta[j]);
        if (moved > L.reach[j]) L.reach[j] = moved;
    }
    place(b, r, &w, L.beta);
    b->now.pressure = L.pressure + L.beta[3];
    for (j = 0; j < 3; j++) b->now.pressure += L.beta[j] * w.col[(size_t)j * w.len + b->p.n];
    L.frames++;
    b->frame.live = L;
    b->frame.stale_geometry = 1;
    *moved = frame_move(b, r, L.beta, was, far, &finite);
    if (!finite || !fbf__is_finite(b->now.pressure))
        return fbf__body_fail(b, FBF_E_NOT_FINITE, "a drag frame's position or pressure is not "
                              "finite");
    return FBF_OK;
}

/* Whether face o of the prefix can have turned by its own spreads: sum_j reach_j G_j(f) /
 * eps_f > 1, the bound of fold_slack before kappa_f's max over the directions (eps_f's halving
 * covers the sum's rounding). */
static int may_turn(const fbf__face_kappa *o, const double *reach)
{
    double sum = 0.0;
    int j;
    for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) sum += reach[j] * o->weight[j];
    return !(sum <= 1.0);
}

/* The faces of the reference's prefix that can have turned (fold_slack), stamped; -1 when
 * more than F / FOLD_SHARE. The prefix is where kappa_f sum_j reach_j c_j > 1; of it, the faces
 * whose own spreads bound their move within their slack are not checked either. */
static int faces_to_check(fbf_body *b)
{
    const fbf__frame_live *L = &b->frame.live;
    const fbf__frame_ref *r = &b->frame.ref[L->cur];
    fbf__frame_fold *f = &b->frame.fold;
    const int F = b->p.NFaces;
    double reach = 0.0;
    int q, j, count = 0;
    for (j = 0; j < FBF__FRAME_DIRECTIONS; j++) reach += L->reach[j] * r->scale[j];
    f->stamp++;
    for (q = 0; q < F && r->order[q].kappa * reach > 1.0; q++) {
        if (!may_turn(&r->order[q], L->reach)) continue;
        if (count >= F / FOLD_SHARE) return -1;
        f->face_seen[r->order[q].face] = f->stamp;
        f->faces[count++] = r->order[q].face;
    }
    return count;
}

/* The whole check of fbf__first_inverted_face, on the geometry of the start and of now. */
static int whole_check(fbf_body *b)
{
    const fbf_paper *p = &b->p;
    double *keep[3] = {b->p.X, b->p.Y, b->p.Z};
    int d;
    b->p.X = b->start[0], b->p.Y = b->start[1], b->p.Z = b->start[2];
    fbf__body_geometry(b); /* of the start, which passed it */
    for (d = 0; d < 3; d++) {
        double *a = d == 0 ? p->PerpendicularFaceX : d == 1 ? p->PerpendicularFaceY
                                                            : p->PerpendicularFaceZ;
        memcpy(b->start_normals[d], a, ((size_t)p->NFaces + 1) * sizeof(double));
    }
    b->p.X = keep[0], b->p.Y = keep[1], b->p.Z = keep[2];
    if (fbf__body_geometry(b) != FBF_OK) return -1;
    return fbf__first_inverted_face(p, b->model->face_neighbours, b->rest, b->start_normals,
                                    b->start, b->now.winding, b->next_winding);
}

int fbf__frame_first_inverted(fbf_body *b, int *full)
{
    fbf__frame_fold *f = &b->frame.fold;
    const int count = faces_to_check(b);
    *full = count < 0;
    f->count = count;
    if (*full) { /* every face, as a step's check; a new reference next frame */
        b->frame.live.renew_fold = 1;
        return whole_check(b);
    }
    return fbf__first_inverted_face_among(&b->p, b->model->face_neighbours, b->rest, b->start,
                                          b->now.winding, f->faces, count, f->face_seen,
                                          f->stamp, &f->changes);
}

void fbf__frame_commit_windings(fbf_body *b, int full)
{
    const fbf__winding_changes *c = &b->frame.fold.changes;
    int q;
    if (full) {
        memcpy(b->now.winding, b->next_winding, 3 * (size_t)b->p.NFaces);
        return;
    }
    for (q = 0; q < c->count; q++) b->now.winding[c->at[q]] = c->to[q];
}
