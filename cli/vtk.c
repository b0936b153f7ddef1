/* The VTK legacy writer: ASCII POLYDATA, every number %.17g (reads back bit for bit). */
#include "cli.h"

#include <stdio.h>

static void vectors(FILE *out, const char *name, int n, const double *v)
{
    int i;
    fprintf(out, "VECTORS %s double\n", name);
    for (i = 0; i < n; i++)
        fprintf(out, "%.17g %.17g %.17g\n", v[3 * i], v[3 * i + 1], v[3 * i + 2]);
}

static void field_data(FILE *out, const cli_frame *f)
{
    fprintf(out, "FIELD FieldData 5\n");
    fprintf(out, "pressure 1 1 double\n%.17g\n", f->pressure);
    fprintf(out, "volume 1 1 double\n%.17g\n", f->volume);
    fprintf(out, "rest_volume 1 1 double\n%.17g\n", f->rest_volume);
    fprintf(out, "step 1 1 int\n%d\n", f->step);
    fprintf(out, "steps 1 1 int\n%d\n", f->steps);
}

static void geometry(FILE *out, const cli_frame *f)
{
    int i;
    fprintf(out, "POINTS %d double\n", f->vertex_count);
    for (i = 0; i < f->vertex_count; i++)
        fprintf(out, "%.17g %.17g %.17g\n", f->positions[3 * i], f->positions[3 * i + 1],
                f->positions[3 * i + 2]);
    fprintf(out, "POLYGONS %d %d\n", f->triangle_count, 4 * f->triangle_count);
    for (i = 0; i < f->triangle_count; i++)
        fprintf(out, "3 %d %d %d\n", f->triangles[3 * i], f->triangles[3 * i + 1],
                f->triangles[3 * i + 2]);
}

static void point_data(FILE *out, const cli_frame *f)
{
    int i;
    fprintf(out, "POINT_DATA %d\n", f->vertex_count);
    vectors(out, "displacement", f->vertex_count, f->displacement);
    vectors(out, "contact_force", f->vertex_count, f->contact);
    vectors(out, "reaction", f->vertex_count, f->reaction);
    vectors(out, "applied_force", f->vertex_count, f->applied);
    fprintf(out, "SCALARS fixed int 1\nLOOKUP_TABLE default\n");
    for (i = 0; i < f->vertex_count; i++) fprintf(out, "%u\n", f->fixed[i]);
}

static void cell_data(FILE *out, const cli_frame *f)
{
    int i;
    fprintf(out, "CELL_DATA %d\nSCALARS pressure double 1\nLOOKUP_TABLE default\n",
            f->triangle_count);
    for (i = 0; i < f->triangle_count; i++) fprintf(out, "%.17g\n", f->pressure);
}

int cli_write_vtk(const char *path, const cli_frame *f)
{
    FILE *out = fopen(path, "w");
    int bad;
    if (!out) return -1;
    fprintf(out, "# vtk DataFile Version 3.0\nfiberfluid %s: step %d of %d\nASCII\n"
                 "DATASET POLYDATA\n", fbf_version_string(), f->step, f->steps);
    field_data(out, f);
    geometry(out, f);
    point_data(out, f);
    cell_data(out, f);
    bad = ferror(out);
    return fclose(out) == 0 && !bad ? 0 : -1;
}
