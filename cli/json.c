/* A small JSON writer: commas and nesting kept in cli_json. */
#include "cli.h"

#include <math.h>

static void separate(cli_json *j)
{
    if (j->depth > 0 && !j->first[j->depth]) fputc(',', j->out);
    if (j->depth > 0) j->first[j->depth] = 0;
}

void json_open(cli_json *j, FILE *out, char bracket)
{
    if (out) j->out = out, j->depth = 0;
    separate(j);
    fputc(bracket, j->out);
    j->first[++j->depth] = 1;
}

void json_close(cli_json *j, char bracket)
{
    fputc(bracket, j->out);
    j->depth--;
    if (j->depth == 0) fputc('\n', j->out);
}

/* s in quotes, escaped. A byte that is not UTF-8 (a path may hold any) is written as \udcXX,
 * as Python's surrogateescape reads it: os.fsencode gives the path's bytes back. */
static void quoted(FILE *out, const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    fputc('"', out);
    while (p && *p) {
        const int n = cli_utf8_length(p);
        if (*p == '"' || *p == '\\') fprintf(out, "\\%c", *p);
        else if (*p == '\n') fputs("\\n", out);
        else if (*p < 0x20) fprintf(out, "\\u%04x", *p);
        else if (!n) fprintf(out, "\\udc%02x", *p);
        else fwrite(p, 1, (size_t)n, out);
        p += n ? n : 1;
    }
    fputc('"', out);
}

void json_key(cli_json *j, const char *key)
{
    separate(j);
    quoted(j->out, key);
    fputc(':', j->out);
    j->first[j->depth] = 1; /* the value follows without a comma */
}

void json_number(cli_json *j, double v)
{
    separate(j);
    if (isfinite(v)) fprintf(j->out, "%.17g", v);
    else fputs("null", j->out);
}

void json_int(cli_json *j, long long v)
{
    separate(j);
    fprintf(j->out, "%lld", v);
}

void json_string(cli_json *j, const char *s)
{
    separate(j);
    quoted(j->out, s);
}

void json_vector(cli_json *j, const double v[3])
{
    int k;
    json_open(j, NULL, '[');
    for (k = 0; k < 3; k++) json_number(j, v[k]);
    json_close(j, ']');
}
