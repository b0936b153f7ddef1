/* The VTK writers: XML PolyData (.vtp), XML UnstructuredGrid (.vtu), legacy ASCII (.vtk, as an
 * UNSTRUCTURED_GRID of triangles, which meshio reads: it refuses legacy POLYDATA), and the .pvd
 * collection. Every number is printed with %.17g, so a file reads back bit for bit. The same
 * surface (points, triangles, point arrays, field data) goes into each format: the quantities
 * that are one number for the body (pressure, volume...) are field data only, never cell
 * arrays. */
#include "cli.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

static void print_values(FILE *out, const cli_point_array *a, int n)
{
    int i, k;
    for (i = 0; i < n; i++) {
        if (a->flags) fprintf(out, "%u\n", a->flags[i]);
        else
            for (k = 0; k < a->components; k++)
                fprintf(out, "%.17g%c", a->values[a->components * i + k],
                        k + 1 == a->components ? '\n' : ' ');
    }
}

static void print_field_values(FILE *out, const cli_field_value *f)
{
    int k;
    for (k = 0; k < f->components; k++) {
        if (f->integer) fprintf(out, "%d", (int)f->value[k]);
        else fprintf(out, "%.17g", f->value[k]);
        fputc(k + 1 == f->components ? '\n' : ' ', out);
    }
}

/* ---- XML text --------------------------------------------------------------------------------- */

/* The length of the UTF-8 character at s if XML 1.0 allows it (tab, newline, carriage return,
 * U+0020 and above but U+FFFE and U+FFFF), else 0. */
static int xml_char(const unsigned char *s)
{
    const int n = cli_utf8_length(s);
    if (n == 1) return s[0] >= 0x20 || s[0] == '\t' || s[0] == '\n' || s[0] == '\r';
    if (n == 3 && s[0] == 0xef && s[1] == 0xbf && (s[2] == 0xbe || s[2] == 0xbf)) return 0;
    return n;
}

int cli_xml_text_ok(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    while (*p) {
        const int n = xml_char(p);
        if (!n || *p < 0x20 || *p == 0x7f) return 0; /* no control character: names are a line */
        p += n;
    }
    return 1;
}

/* s in an attribute value between double quotes: the five XML specials as entities. (The names
 * in it passed cli_xml_text_ok: cli_run refuses the others.) */
static void xml_attribute(FILE *out, const char *s)
{
    for (; *s; s++) {
        if (*s == '&') fputs("&amp;", out);
        else if (*s == '<') fputs("&lt;", out);
        else if (*s == '>') fputs("&gt;", out);
        else if (*s == '"') fputs("&quot;", out);
        else if (*s == '\'') fputs("&apos;", out);
        else fputc(*s, out);
    }
}

/* "<!-- s -->": XML forbids "--" inside a comment and a '-' right before "-->", so a space goes
 * between two '-' ("a--b" is written "a- -b"), and the space before "-->" follows a last '-'.
 * Entities mean nothing in a comment: &, < and > stay as they are. */
static void xml_comment(FILE *out, const char *s)
{
    char before = ' ';
    fputs("<!-- ", out);
    for (; *s; before = *s++) {
        if (*s == '-' && before == '-') fputc(' ', out);
        fputc(*s, out);
    }
    fputs(" -->\n", out);
}

/* ---- XML (.vtp, .vtu) ------------------------------------------------------------------------- */

static void xml_field_data(FILE *out, const cli_surface *s)
{
    int f;
    if (!s->field_count) return;
    fputs("<FieldData>\n", out);
    for (f = 0; f < s->field_count; f++) {
        const cli_field_value *v = s->fields + f;
        fprintf(out, "<DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" "
                     "NumberOfTuples=\"1\" format=\"ascii\">\n",
                v->integer ? "Int32" : "Float64", v->name, v->components);
        print_field_values(out, v);
        fputs("</DataArray>\n", out);
    }
    fputs("</FieldData>\n", out);
}

static void xml_point_data(FILE *out, const cli_surface *s)
{
    int a;
    fputs("<PointData>\n", out);
    for (a = 0; a < s->array_count; a++) {
        const cli_point_array *p = s->arrays + a;
        fprintf(out, "<DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" "
                     "format=\"ascii\">\n",
                p->flags ? "Int32" : "Float64", p->name, p->flags ? 1 : p->components);
        print_values(out, p, s->vertex_count);
        fputs("</DataArray>\n", out);
    }
    fputs("</PointData>\n", out);
}

static void xml_points(FILE *out, const cli_surface *s)
{
    cli_point_array p;
    memset(&p, 0, sizeof p);
    p.components = 3, p.values = s->positions;
    fputs("<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
          out);
    print_values(out, &p, s->vertex_count);
    fputs("</DataArray>\n</Points>\n", out);
}

/* The triangles as connectivity and offsets (and, in a .vtu, their cell types: 5, a triangle). */
static void xml_cells(FILE *out, const cli_surface *s, int grid)
{
    int i;
    fprintf(out, "<%s>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n",
            grid ? "Cells" : "Polys");
    for (i = 0; i < s->triangle_count; i++)
        fprintf(out, "%d %d %d\n", s->triangles[3 * i], s->triangles[3 * i + 1],
                s->triangles[3 * i + 2]);
    fputs("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n", out);
    for (i = 0; i < s->triangle_count; i++) fprintf(out, "%d\n", 3 * (i + 1));
    fputs("</DataArray>\n", out);
    if (grid) {
        fputs("<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n", out);
        for (i = 0; i < s->triangle_count; i++) fputs("5\n", out);
        fputs("</DataArray>\n", out);
    }
    fprintf(out, "</%s>\n", grid ? "Cells" : "Polys");
}

static void write_xml(FILE *out, const cli_surface *s, int grid)
{
    const char *type = grid ? "UnstructuredGrid" : "PolyData";
    fputs("<?xml version=\"1.0\"?>\n", out);
    xml_comment(out, s->title);
    fprintf(out, "<VTKFile type=\"%s\" version=\"1.0\" byte_order=\"LittleEndian\" "
                 "header_type=\"UInt64\">\n<%s>\n", type, type);
    xml_field_data(out, s);
    if (grid)
        fprintf(out, "<Piece NumberOfPoints=\"%d\" NumberOfCells=\"%d\">\n", s->vertex_count,
                s->triangle_count);
    else
        fprintf(out, "<Piece NumberOfPoints=\"%d\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
                     "NumberOfStrips=\"0\" NumberOfPolys=\"%d\">\n",
                s->vertex_count, s->triangle_count);
    xml_point_data(out, s);
    xml_points(out, s);
    xml_cells(out, s, grid);
    fprintf(out, "</Piece>\n</%s>\n</VTKFile>\n", type);
}

/* ---- legacy (.vtk) ---------------------------------------------------------------------------- */

/* The legacy header's title line holds at most 256 characters (the format's limit): the title's
 * first 255 bytes, cut before a UTF-8 continuation byte (a character is not split). */
static int legacy_title_length(const char *title)
{
    int n = (int)strlen(title);
    if (n <= 255) return n;
    for (n = 255; n > 0 && ((unsigned char)title[n] & 0xc0) == 0x80; n--) continue;
    return n;
}

static void write_legacy(FILE *out, const cli_surface *s)
{
    cli_point_array p;
    int i, a;
    fprintf(out, "# vtk DataFile Version 3.0\n%.*s\nASCII\nDATASET UNSTRUCTURED_GRID\n",
            legacy_title_length(s->title), s->title);
    memset(&p, 0, sizeof p);
    p.components = 3, p.values = s->positions;
    fprintf(out, "POINTS %d double\n", s->vertex_count);
    print_values(out, &p, s->vertex_count);
    fprintf(out, "CELLS %d %d\n", s->triangle_count, 4 * s->triangle_count);
    for (i = 0; i < s->triangle_count; i++)
        fprintf(out, "3 %d %d %d\n", s->triangles[3 * i], s->triangles[3 * i + 1],
                s->triangles[3 * i + 2]);
    fprintf(out, "CELL_TYPES %d\n", s->triangle_count);
    for (i = 0; i < s->triangle_count; i++) fputs("5\n", out);
    /* the field data after the cells (VTK reads it anywhere in the dataset; meshio keeps it as
     * field data only there: right after DATASET it drops it) */
    if (s->field_count) fprintf(out, "FIELD FieldData %d\n", s->field_count);
    for (i = 0; i < s->field_count; i++) {
        fprintf(out, "%s %d 1 %s\n", s->fields[i].name, s->fields[i].components,
                s->fields[i].integer ? "int" : "double");
        print_field_values(out, s->fields + i);
    }
    if (s->array_count) fprintf(out, "POINT_DATA %d\n", s->vertex_count);
    for (a = 0; a < s->array_count; a++) {
        const cli_point_array *v = s->arrays + a;
        if (v->flags) fprintf(out, "SCALARS %s int 1\nLOOKUP_TABLE default\n", v->name);
        else if (v->components == 3) fprintf(out, "VECTORS %s double\n", v->name);
        else fprintf(out, "SCALARS %s double %d\nLOOKUP_TABLE default\n", v->name, v->components);
        print_values(out, v, s->vertex_count);
    }
}

int cli_write_surface(const char *path, int format, const cli_surface *s)
{
    FILE *out;
    int bad;
    errno = 0; /* a failure's reason (run_write_failed) */
    if (!(out = fopen(path, "w"))) return -1;
    if (format == CLI_FORMAT_VTK) write_legacy(out, s);
    else write_xml(out, s, format == CLI_FORMAT_VTU);
    bad = ferror(out);
    return fclose(out) == 0 && !bad ? 0 : -1;
}

int cli_write_pvd(const char *path, const char *ext, const char *comment, int count,
                  const cli_pvd_entry *e)
{
    FILE *out;
    int i, bad;
    errno = 0;
    if (!(out = fopen(path, "w"))) return -1;
    fputs("<?xml version=\"1.0\"?>\n", out);
    xml_comment(out, comment);
    fputs("<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" "
          "header_type=\"UInt64\">\n<Collection>\n", out);
    for (i = 0; i < count; i++) {
        fprintf(out, "<DataSet timestep=\"%.17g\" group=\"\" part=\"%d\" file=\"", e[i].time,
                e[i].part);
        xml_attribute(out, e[i].file);
        fprintf(out, ".%s\"/>\n", ext);
    }
    fputs("</Collection>\n</VTKFile>\n", out);
    bad = ferror(out);
    return fclose(out) == 0 && !bad ? 0 : -1;
}
