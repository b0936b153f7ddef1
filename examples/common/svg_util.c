#include "svg_util.h"

#include <math.h>

void svg_put_text(FILE *out, const char *s)
{
    for (; s && *s; s++) {
        if (*s == '&') fputs("&amp;", out);
        else if (*s == '<') fputs("&lt;", out);
        else if (*s == '>') fputs("&gt;", out);
        else fputc(*s, out);
    }
}

double svg_round_step(double span, int target_count)
{
    const double raw = span / target_count, p = pow(10, floor(log10(raw))), r = raw / p;
    return r < 1.5 ? p : r < 3.5 ? 2 * p : r < 7.5 ? 5 * p : 10 * p;
}

double svg_ticks(double *lo, double *hi)
{
    double span = *hi - *lo, p, step;
    if (!(span > 0)) { /* one value: a unit (or its own size) around it */
        span = fabs(*hi) > 0 ? fabs(*hi) : 1;
        *lo -= span / 2, *hi += span / 2;
        span = *hi - *lo;
    }
    p = pow(10, floor(log10(span / 5)));
    step = span / p < 10 ? p : span / p < 20 ? 2 * p : 5 * p;
    *lo = step * floor(*lo / step + 1e-9);
    *hi = step * ceil(*hi / step - 1e-9);
    return step;
}

void svg_open(FILE *out, double width, double height)
{
    fprintf(out, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                 "viewBox=\"0 0 %.0f %.0f\" " SVG_FONT ">\n"
                 "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
            width, height, width, height);
}
