/*
 * The performance targets, each PASS or FAIL against its limit, from the two tables:
 *   (a) BLOCK step 1 (factor + first step) at N = 642 >= 20x faster than OpenBLAS dgetrf + dgetrs
 *       (1 thread) on the paper's system, with the same answer. The verdict takes the whole first
 *       fbf_body_step (its assembly included) against dgetrf + dgetrs alone (fbf_matrix_A not
 *       counted); the line also gives the ratio with both assemblies and with neither;
 *   (b) a linear-mode step (BLOCK) at N = 642 <= 1/10 of one OpenBLAS dgetrs (1 thread);
 *   (c) our Cholesky within 2x of dpotrf (1 thread) at n = 2562, our LU within 2x of dgetrf at
 *       n = 3*642+1;
 *   (d) N = 10242: factor + 10 steps completes with BLOCK or SPARSE; its time and memory next to
 *       the dense LU's estimate.
 * A target whose rows this run did not measure (--quick, a skipped row) is "not measured".
 * Targets e1, e2 (culling) are bench_cull.c's, f1, f2 (exact volume per increment) bench_steps.c's,
 * g1 .. g3 (a pressing paddle increment; at N = 10242 under the default column cap and against
 * none, issue 22) bench_contact.c's, h1 .. h6 (interactive rates, issue 13: a
 * nonlinear drag frame, CG increments against a factorization, a frame with a new fix, drag
 * frames from columns) bench_interactive.c's.
 */
#include "bench.h"

#include <string.h>

#define ICO_642 "icosphere-642"
#define ICO_10242 "icosphere-10242"

static const solver_row *measured(const solver_table *t, const char *mesh, solver_method m)
{
    const solver_row *r = solver_find(t, mesh, m);
    return r && r->status == ROW_OK ? r : NULL;
}

/* The rows of the library's solver `solver` and of an OpenBLAS reference that ran on mesh. */
static const solver_row *measured_solver(const solver_table *t, const char *mesh,
                                         fbf_solver solver)
{
    return measured(t, mesh, method_of_solver(solver));
}

static const solver_row *measured_blas(const solver_table *t, const char *mesh, blas_reference r)
{
    return measured(t, mesh, method_of_blas(r));
}

static bench_target *target_new(bench_target *out, int *count, const char *id, double value,
                                double limit, int pass)
{
    bench_target *g = &out[(*count)++];
    memset(g, 0, sizeof *g);
    snprintf(g->id, sizeof g->id, "%s", id);
    g->value = value;
    g->limit = limit;
    g->verdict = pass;
    return g;
}

/* A target whose rows did not run: `what` says what it compares. */
static void target_unmeasured(bench_target *out, int *count, const char *id, double limit,
                              const char *what)
{
    bench_target *g = target_new(out, count, id, 0, limit, -1);
    snprintf(g->text, sizeof g->text, "%s", what);
}

static void target_a(const solver_table *t, bench_target *out, int *count)
{
    const solver_row *b = measured_solver(t, ICO_642, FBF_SOLVER_BLOCK);
    const solver_row *r = measured_blas(t, ICO_642, BLAS_1T);
    const solver_row *rn = measured_blas(t, ICO_642, BLAS_NT);
    bench_target *g;
    char threads[48] = "";
    double speedup;
    int same;
    if (!b || !r) {
        target_unmeasured(out, count, "a", 20, "BLOCK step 1 vs dgetrf + dgetrs at N = 642");
        return;
    }
    speedup = r->first / b->first;
    same = b->diff >= 0 && b->diff <= SAME_ANSWER && r->diff >= 0 && r->diff <= SAME_ANSWER;
    if (rn) snprintf(threads, sizeof threads, "%.1fx vs default threads; ", rn->first / b->first);
    g = target_new(out, count, "a", speedup, 20, speedup >= 20 && same);
    snprintf(g->text, sizeof g->text,
             "BLOCK factor + first step at N = 642: %.6f s vs OpenBLAS 1t dgetrf + dgetrs "
             "%.6f s = %.1fx faster (target >= 20x; %sboth with assembly %.1fx, both without "
             "%.1fx; factor alone %.1fx); max diff vs dense LU %.2e, OpenBLAS's %.2e (same "
             "answer: <= %.0e)",
             b->first, r->first, speedup, threads, (r->first + r->assembly) / b->first,
             r->first / (b->first - b->assembly), r->factor / b->factor, b->diff, r->diff,
             SAME_ANSWER);
}

static void target_b(const solver_table *t, bench_target *out, int *count)
{
    const solver_row *b = measured_solver(t, ICO_642, FBF_SOLVER_BLOCK);
    const solver_row *r = measured_blas(t, ICO_642, BLAS_1T);
    bench_target *g;
    double ratio;
    if (!b || !r) {
        target_unmeasured(out, count, "b", 0.1, "BLOCK linear-mode step vs one dgetrs at N = 642");
        return;
    }
    ratio = b->step / r->step;
    g = target_new(out, count, "b", ratio, 0.1, ratio <= 0.1);
    snprintf(g->text, sizeof g->text,
             "BLOCK linear-mode step at N = 642: %.3e s vs one OpenBLAS 1t dgetrs %.3e s = "
             "%.4f of it, 1/%.1f (target <= 1/10); of the step, fbf_timings.solve %.3e s",
             b->step, r->step, ratio, 1.0 / ratio, b->step_solve);
}

static void target_kernel(const bench_table *k, bench_target *out, int *count, const char *id,
                          const char *section, int n, const char *lapack)
{
    const bench_row *r = table_find(k, section, "decompose", n);
    bench_target *g;
    double ratio;
    if (!r) {
        g = target_new(out, count, id, 0, 2, -1);
        snprintf(g->text, sizeof g->text, "%s decompose vs %s at n = %d", section, lapack, n);
        return;
    }
    ratio = r->fbf / r->blas1;
    g = target_new(out, count, id, ratio, 2, ratio <= 2);
    snprintf(g->text, sizeof g->text,
             "our %s at n = %d: %.6f s vs %s (1 thread) %.6f s = %.2fx its time (target <= 2x)",
             section, n, r->fbf, lapack, r->blas1, ratio);
}

/* The OpenBLAS row with the largest n that ran, for the dense LU's estimate. */
static const solver_row *largest_reference(const solver_table *t, blas_reference ref)
{
    const solver_row *best = NULL;
    const solver_method m = method_of_blas(ref);
    int i;
    for (i = 0; i < t->count; i++) {
        const solver_row *r = &t->rows[i];
        if (r->method == m && r->status == ROW_OK && (!best || r->n > best->n)) best = r;
    }
    return best;
}

static double gflops_dgetrf(const solver_row *r)
{
    const double n = r->n;
    return 2.0 / 3.0 * n * n * n / r->factor * 1e-9;
}

static void target_d(const solver_table *t, bench_target *out, int *count)
{
    const solver_row *b = measured_solver(t, ICO_10242, FBF_SOLVER_BLOCK);
    const solver_row *s = measured_solver(t, ICO_10242, FBF_SOLVER_SPARSE);
    const solver_row *r1 = largest_reference(t, BLAS_1T), *rn = largest_reference(t, BLAS_NT);
    const solver_row *done = b ? b : s;
    const solver_row *any = solver_find(t, ICO_10242, method_of_solver(FBF_SOLVER_BLOCK));
    const double n = 3.0 * 10242 + 1, flops = 2.0 / 3.0 * n * n * n, bytes = 8.0 * n * n;
    char dense[160] = "dense LU estimate: no OpenBLAS row measured";
    char sparse[96] = "";
    bench_target *g;
    if (!any) {
        target_unmeasured(out, count, "d", 0, "N = 10242 factor + 10 steps with BLOCK or SPARSE");
        return;
    }
    if (r1)
        snprintf(dense, sizeof dense,
                 "dense LU estimate: %.2f GB, %.3g flop = %.0f s at %.1f GFLOP/s (dgetrf 1t, "
                 "n = %d)",
                 bytes / 1e9, flops, flops / (gflops_dgetrf(r1) * 1e9), gflops_dgetrf(r1), r1->n);
    if (r1 && rn) {
        char more[64];
        snprintf(more, sizeof more, ", %.0f s at %.1f (default threads)",
                 flops / (gflops_dgetrf(rn) * 1e9), gflops_dgetrf(rn));
        strncat(dense, more, sizeof dense - strlen(dense) - 1);
    }
    if (b && s)
        snprintf(sparse, sizeof sparse, "; SPARSE %.1f s, %.0f MB", s->total, s->rss_mb);
    g = target_new(out, count, "d", done ? done->total : 0, 0, done != NULL);
    if (done)
        snprintf(g->text, sizeof g->text,
                 "N = 10242 factor + 10 steps with %s: %.1f s, peak %.0f MB RSS (fbf %.0f MB)%s; "
                 "%s",
                 b ? "BLOCK" : "SPARSE", done->total, done->rss_mb, done->fbf_mb, sparse, dense);
    else
        snprintf(g->text, sizeof g->text,
                 "N = 10242 factor + 10 steps did not complete with BLOCK or SPARSE (%.160s); %s",
                 any->note, dense);
}

int targets_evaluate(const bench_table *kernels, const solver_table *solvers,
                     const bench_options *o, bench_target *out)
{
    int count = 0, i;
    target_a(solvers, out, &count);
    target_b(solvers, out, &count);
    target_kernel(kernels, out, &count, "c1", "cholesky", 2562, "dpotrf");
    target_kernel(kernels, out, &count, "c2", "lu", 3 * 642 + 1, "dgetrf");
    target_d(solvers, out, &count);
    for (i = 0; i < count; i++)
        if (out[i].verdict < 0)
            strncat(out[i].text, o->quick ? ": not in a --quick run" : ": its rows did not run",
                    sizeof out[i].text - strlen(out[i].text) - 1);
    return count;
}

static const char *verdict(int v) { return v > 0 ? "PASS" : v == 0 ? "FAIL" : "not measured"; }

void targets_print(const bench_target *t, int count, FILE *out)
{
    int i;
    fprintf(out, "\ntargets:\n");
    for (i = 0; i < count; i++) {
        char id[12];
        snprintf(id, sizeof id, "(%s)", t[i].id);
        fprintf(out, "  %-5s %-12s %s\n", id, verdict(t[i].verdict), t[i].text);
    }
}

void targets_json(const bench_target *t, int count, FILE *f)
{
    int i;
    fprintf(f, "  \"targets\": [\n");
    for (i = 0; i < count; i++) {
        fprintf(f, "    {\"id\": \"%s\", \"verdict\": \"%s\", \"value\": %.6g, \"limit\": %.6g, "
                   "\"text\": ",
                t[i].id, verdict(t[i].verdict), t[i].value, t[i].limit);
        json_string(f, t[i].text);
        fprintf(f, "}%s\n", i + 1 < count ? "," : "");
    }
    fprintf(f, "  ]");
}
