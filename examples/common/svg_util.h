/* What svg.c and svg_plot.c share: text escaping, round ticks, fonts. Private to them. */
#ifndef FBF_EXAMPLE_SVG_UTIL_H
#define FBF_EXAMPLE_SVG_UTIL_H

#include <stdio.h>

#define SVG_FONT "font-family=\"Helvetica, Arial, sans-serif\""

/* Writes s with &, < and > escaped; NULL writes nothing. */
void svg_put_text(FILE *out, const char *s);
/* A round step (1, 2 or 5 times a power of ten) near span / target_count. */
double svg_round_step(double span, int target_count);
/* Round ticks for [lo, hi]: a step giving 4 to 10 intervals, lo and hi widened to multiples of
 * it (an empty range is widened around its value first). Returns the step. */
double svg_ticks(double *lo, double *hi);
/* Writes "<svg ...>" with a white background of the given size. */
void svg_open(FILE *out, double width, double height);

#endif
