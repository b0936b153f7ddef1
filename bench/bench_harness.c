/*
 * The harness of fbf-bench: timing (now, median), the kernel table (filled by bench_kernels.c),
 * the machine the run measured, and JSON strings.
 */
#define _POSIX_C_SOURCE 200809L

#include "bench.h"

#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

/* ---------------------------------------------------------------------------------------------
 * Timing.
 */
double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

/* Median of t[0..count-1] (sorts t). */
double median(double *t, int count)
{
    qsort(t, (size_t)count, sizeof *t, cmp_double);
    return count % 2 ? t[count / 2] : 0.5 * (t[count / 2 - 1] + t[count / 2]);
}

/* JSON string without quotes or backslashes inside (they become '_'). */
void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) fputc(*s == '"' || *s == '\\' || (unsigned char)*s < 32 ? '_' : *s, f);
    fputc('"', f);
}

/* ---------------------------------------------------------------------------------------------
 * The kernel table.
 */
void table_add(bench_table *t, const char *section, const char *operation, int n, double flops,
               double fbf, double blas1, double blasn, double max_rel_diff)
{
    bench_row *r;
    if (t->count >= MAX_ROWS) return;
    r = &t->rows[t->count++];
    snprintf(r->section, sizeof r->section, "%s", section);
    snprintf(r->operation, sizeof r->operation, "%s", operation);
    r->n = n;
    r->flops = flops;
    r->fbf = fbf;
    r->blas1 = blas1;
    r->blasn = blasn;
    r->max_rel_diff = max_rel_diff;
}

const bench_row *table_find(const bench_table *t, const char *section, const char *operation,
                            int n)
{
    int i;
    for (i = 0; i < t->count; i++)
        if (t->rows[i].n == n && strcmp(t->rows[i].section, section) == 0 &&
            strcmp(t->rows[i].operation, operation) == 0)
            return &t->rows[i];
    return NULL;
}

static double gflops(const bench_row *r) { return r->flops > 0 ? 1e-9 * r->flops / r->fbf : 0; }

void table_print(const bench_table *t, const bench_options *o, FILE *out)
{
    char blasn[32];
    int i;
    snprintf(blasn, sizeof blasn, "OpenBLAS %dt [s]", o->blas_threads);
    fprintf(out, "\n%-8s %-15s %6s %15s %8s %15s %7s %15s %13s\n", "section", "operation", "n",
            "fiberfluid [s]", "GFLOP/s", "OpenBLAS 1t [s]", "ratio", blasn, "max rel diff");
    for (i = 0; i < t->count; i++) {
        const bench_row *r = &t->rows[i];
        fprintf(out, "%-8s %-15s %6d %15.6f %8.1f %15.6f %7.2f %15.6f %13.2e\n", r->section,
                r->operation, r->n, r->fbf, gflops(r), r->blas1, r->fbf / r->blas1, r->blasn,
                r->max_rel_diff);
    }
    fprintf(out, "ratio = fiberfluid / OpenBLAS single thread (below 1: fiberfluid is faster)\n");
}

void table_json(const bench_table *t, FILE *f)
{
    int i;
    fprintf(f, "  \"rows\": [\n");
    for (i = 0; i < t->count; i++) {
        const bench_row *r = &t->rows[i];
        fprintf(f, "    {\"section\": ");
        json_string(f, r->section);
        fprintf(f, ", \"operation\": ");
        json_string(f, r->operation);
        fprintf(f,
                ", \"n\": %d, \"flops\": %.6g, \"fiberfluid_s\": %.9g, \"openblas_1t_s\": %.9g, "
                "\"openblas_default_s\": %.9g, \"ratio_1t\": %.6g, \"max_rel_diff\": %.3g}%s\n",
                r->n, r->flops, r->fbf, r->blas1, r->blasn, r->fbf / r->blas1, r->max_rel_diff,
                i + 1 < t->count ? "," : "");
    }
    fprintf(f, "  ]");
}

/* ---------------------------------------------------------------------------------------------
 * The machine.
 */
void machine_read(machine_info *m)
{
    struct utsname u;
    char line[512];
    FILE *f;
    const char *cfg = openblas_get_config();

    snprintf(m->system, sizeof m->system, "unknown");
    snprintf(m->cpu, sizeof m->cpu, "unknown");
    m->cores = 0;
    if (uname(&u) == 0)
        snprintf(m->system, sizeof m->system, "%s %s %s", u.sysname, u.release, u.machine);
    f = fopen("/proc/cpuinfo", "r");
    if (f) {
        while (fgets(line, sizeof line, f)) {
            char *colon = strchr(line, ':');
            if (strncmp(line, "processor", 9) == 0) m->cores++;
            if (strncmp(line, "model name", 10) == 0 && colon && m->cores == 1) {
                colon += strspn(colon + 1, " \t") + 1;
                colon[strcspn(colon, "\n")] = '\0';
                snprintf(m->cpu, sizeof m->cpu, "%s", colon);
            }
        }
        fclose(f);
    }
    snprintf(m->blas, sizeof m->blas, "%s", cfg ? cfg : "unknown");
    m->memory_gb = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE) / 1e9;
    snprintf(m->simd, sizeof m->simd, "baseline");
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
    __builtin_cpu_init();
    snprintf(m->simd, sizeof m->simd, "sse2%s%s%s", __builtin_cpu_supports("avx2") ? " avx2" : "",
             __builtin_cpu_supports("fma") ? " fma" : "",
             __builtin_cpu_supports("avx512f") ? " avx512f" : "");
#endif
}

#ifdef __VERSION__
#define COMPILER "cc " __VERSION__
#else
#define COMPILER "unknown"
#endif

void machine_print(const machine_info *m, const bench_options *o, FILE *out)
{
    fprintf(out,
            "machine : %s\ncpu     : %s\ncores   : %d\nmemory  : %.1f GB\nsimd    : %s\n"
            "compiler: %s\nOpenBLAS: %s (default %d threads)\n",
            m->system, m->cpu, m->cores, m->memory_gb, m->simd, COMPILER, m->blas,
            o->blas_threads);
    fprintf(out, "timing  : median of %d runs, inputs copied before each run (not timed); "
                 "solvers: at most 3 runs above N = 1200, 1 above N = 3000\n",
            o->repeats);
}

void machine_json(const machine_info *m, const bench_options *o, FILE *f)
{
    fprintf(f, "  \"machine\": {\"system\": ");
    json_string(f, m->system);
    fprintf(f, ", \"cpu\": ");
    json_string(f, m->cpu);
    fprintf(f, ", \"cores\": %d, \"memory_gb\": %.3g, \"simd\": ", m->cores, m->memory_gb);
    json_string(f, m->simd);
    fprintf(f, ", \"openblas\": ");
    json_string(f, m->blas);
    fprintf(f, ", \"openblas_threads\": %d}", o->blas_threads);
}
