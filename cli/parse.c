/* Numbers and lists of numbers from the command line. */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

int cli_number(const char *s, double *out)
{
    char *end;
    if (!s || !*s) return -1;
    errno = 0;
    *out = strtod(s, &end);
    return *end == '\0' && errno == 0 && isfinite(*out) ? 0 : -1;
}

int cli_numbers(const char *s, int count, double *out)
{
    int k;
    for (k = 0; k < count; k++) {
        char *end;
        if (!s || !*s) return -1;
        errno = 0;
        out[k] = strtod(s, &end);
        if (end == s || errno != 0 || !isfinite(out[k])) return -1;
        if (k + 1 < count ? *end != ',' : *end != '\0') return -1;
        s = end + 1;
    }
    return 0;
}

int cli_integer(const char *s, long lo, long hi, int *out)
{
    char *end;
    long v;
    if (!s || !*s) return -1;
    errno = 0;
    v = strtol(s, &end, 10);
    if (*end != '\0' || errno != 0 || v < lo || v > hi) return -1;
    *out = (int)v;
    return 0;
}
