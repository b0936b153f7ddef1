/* Vertex selections: `z>15.6`, `x<-3&y>0`, `top`, `bottom=0.1`, `index:0,5,7-9`,
 * `nearest:0,0,1`, `all`, each with an optional axes suffix `:xz` (cli.h). The grammar is the
 * library's fbf_select_vertices (fiberfluid.h), shared with the Python package's Body.select. */
#include "cli.h"

#include <string.h>

int cli_selection_parse(const char *spec, int allow_axes, cli_selection *out, char *error)
{
    memset(out, 0, sizeof *out);
    out->spec = spec;
    out->allow_axes = allow_axes;
    out->axes = FBF_AXIS_ALL;
    return fbf_select_vertices(spec, 0, NULL, 0, NULL, NULL, allow_axes ? &out->axes : NULL,
                               error, CLI_MESSAGE) == FBF_OK ? 0 : -1;
}

int cli_selection_apply(const cli_selection *sel, int n, const double *xyz, int up_axis,
                        unsigned char *mark, char *error)
{
    unsigned axes;
    int count = 0;
    return fbf_select_vertices(sel->spec, n, xyz, up_axis, mark, &count,
                               sel->allow_axes ? &axes : NULL, error, CLI_MESSAGE) == FBF_OK
               ? count : -1;
}
