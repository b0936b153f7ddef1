/* Numbers and lists of numbers from the command line. */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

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

/* The edit distance (insertions, deletions, substitutions, and a swap of two neighbours) of
 * a[0..la) and b, both at most 63 characters. */
static int distance(const char *a, size_t la, const char *b)
{
    int d[64][64];
    const size_t lb = strlen(b);
    size_t i, j;
    if (la > 63 || lb > 63) return 64;
    for (i = 0; i <= la; i++) d[i][0] = (int)i;
    for (j = 0; j <= lb; j++) d[0][j] = (int)j;
    for (i = 1; i <= la; i++)
        for (j = 1; j <= lb; j++) {
            int best = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
            if (d[i - 1][j] + 1 < best) best = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < best) best = d[i][j - 1] + 1;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                d[i - 2][j - 2] + 1 < best)
                best = d[i - 2][j - 2] + 1;
            d[i][j] = best;
        }
    return d[la][lb];
}

const char *cli_nearest(const char *word, size_t len, const char *const *names, int count)
{
    /* len / 2 for a short word: "--ab" is 2 edits from "--bc" and "--grab", as far as from most
     * short options; a long one's typo is at most a third of it */
    const int limit = len > 6 ? (int)len / 3 : len >= 4 ? 2 : (int)len / 2;
    const char *best = NULL;
    int k, best_d = limit + 1;
    for (k = 0; k < count; k++) {
        const int d = distance(word, len, names[k]);
        if (d < best_d) best_d = d, best = names[k];
    }
    return best;
}

/* How far back from p (within text) to the start of its UTF-8 character. */
static size_t character_start(const char *text, size_t p)
{
    while (p > 0 && ((unsigned char)text[p] & 0xc0) == 0x80) p--;
    return p;
}

void cli_abbreviate(char *buf, size_t size, const char *text)
{
    const size_t len = strlen(text);
    size_t head, tail;
    if (len < size) {
        memcpy(buf, text, len + 1);
        return;
    }
    if (size < 8) { /* no room for both ends */
        buf[0] = '\0';
        return;
    }
    head = character_start(text, (size - 4) / 2);
    tail = len - (size - 4 - head);
    while (tail < len && ((unsigned char)text[tail] & 0xc0) == 0x80) tail++; /* a character's start */
    memcpy(buf, text, head);
    memcpy(buf + head, "...", 3);
    memcpy(buf + head + 3, text + tail, len - tail + 1);
}

char *cli_shell_word(const char *text)
{
    static const char safe[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                               "_./+-,:@%=";
    const int dash = text[0] == '-', plain = text[0] && strspn(text, safe) == strlen(text);
    size_t quotes = 0, n;
    const char *c;
    char *out, *o;
    for (c = text; *c; c++) quotes += *c == '\'';
    n = strlen(text) + 3 * quotes + 2 * !plain + 2 * dash + 1;
    if (!(o = out = malloc(n))) return NULL;
    if (dash) *o++ = '.', *o++ = '/';
    if (!plain) *o++ = '\'';
    for (c = text; *c; c++) {
        if (*c == '\'' && !plain) memcpy(o, "'\\''", 4), o += 4; /* close, \', reopen */
        else *o++ = *c;
    }
    if (!plain) *o++ = '\'';
    *o = '\0';
    return out;
}

int cli_utf8_length(const unsigned char *s)
{
    unsigned long c;
    int n, k;
    if (s[0] < 0x80) return s[0] ? 1 : 0;
    n = s[0] >= 0xf0 ? 4 : s[0] >= 0xe0 ? 3 : s[0] >= 0xc2 ? 2 : 0; /* 0xc0, 0xc1: overlong */
    if (!n || s[0] > 0xf4) return 0;
    c = s[0] & (0x7f >> n);
    for (k = 1; k < n; k++) {
        if ((s[k] & 0xc0) != 0x80) return 0; /* also at the string's end */
        c = c << 6 | (s[k] & 0x3f);
    }
    if ((n == 3 && c < 0x800) || (n == 4 && (c < 0x10000 || c > 0x10ffff))) return 0;
    return c >= 0xd800 && c <= 0xdfff ? 0 : n; /* no surrogate */
}
