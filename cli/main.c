/* fiberfluid: the command line. `fiberfluid run|check|repair ...`, --help, --version.
 * Exit codes: 0 ok, 1 the library refused (or a mesh has problems), 2 usage error. */
#include "cli.h"

#include <stdio.h>
#include <string.h>

void cli_usage(FILE *out)
{
    fputs(
"usage: fiberfluid run --mesh FILE.obj [options]     simulate, write OBJ/VTK/SVG into --out\n"
"       fiberfluid check FILE.obj [--tolerance T]   list the mesh's problems (exit 1 if any)\n"
"       fiberfluid repair IN.obj OUT.obj [--tolerance T]\n"
"       fiberfluid --help | --version\n"
"\n"
"run: the loads below are reached at the end of --steps equal steps (step s applies s/steps\n"
"of each), each solved in --increments increments; output after every --every steps.\n"
"  --mesh FILE           closed, outward triangle mesh (OBJ); also the first bare argument\n"
"  --fix SEL[:AXES]      fix the selected vertices (repeatable); AXES: x, y, z, xy, ... (all)\n"
"  --force SEL=FX,FY,FZ  force on each selected vertex (repeatable)\n"
"  --gravity AX,AY,AZ    acceleration of the fluid (Eq. 4 with --density)\n"
"  --young Y|YX,YY,YZ    Young's modulus of the bulk fibers (Eq. 6)          [3]\n"
"  --surface-tension G   gamma of the surface fibers (Eq. 7)                 [3]\n"
"  --density RHO         fluid density                                       [1]\n"
"                        (the defaults are the Python package's, not the library's Y = 1, G = 0)\n"
"  --model fibers|elastic  fibers: the paper's (--young)                [fibers]\n"
"                        elastic: a linearly elastic solid (boundary elements, linear mode)\n"
"  --modulus E           E of --model elastic (--young is then not read)     [1]\n"
"  --poisson NU          Poisson's ratio of --model elastic (0.5 only)     [0.5]\n"
"  --tool SPEC           rigid tool (repeatable), SPEC one of\n"
"                          plane:z=V,normal=NX,NY,NZ   normal out of the solid, toward the body\n"
"                          plane:z=min[-D] | plane:z=max[+D]   at the mesh's lowest/highest z\n"
"                              (also x=, y=): solid below resp. above, normal implied\n"
"                          plane:point=X,Y,Z,normal=NX,NY,NZ\n"
"                          box:center=X,Y,Z,half=HX,HY,HZ   sphere:center=X,Y,Z,radius=R\n"
"                        keys move=DX,DY,DZ (translation over the run), friction=stick\n"
"  --tool-move DX,DY,DZ  move of the last --tool over the run\n"
"  --grab X,Y,Z,R[,rigid]  hold the vertices within R of the point (repeatable; weights\n"
"                        (1 - (r/R)^2)^2, or 1 with rigid), grabbed at the start\n"
"  --grab-move DX,DY,DZ  displacement of the last --grab over the run\n"
"  --steps S [1]  --increments K [1]  --every K [0: the last step only]\n"
"  --mode linear|nonlinear  --solver auto|dense_lu|block|sparse|sparse_lu\n"
"  --stepping midpoint|euler  --volume exact|paper  --bc eliminate|penalty\n"
"  --tolerance T (adaptive increments)  --fiber-cutoff L  --cull-concave (concave meshes)\n"
"  --out DIR [out]  --name NAME [the mesh's file name]  --no-obj --no-vtk --no-svg\n"
"  --up x|y|z [z] (top/bottom, pictures)  --view VX,VY,VZ (camera direction)\n"
"  --units TEXT  --force-unit TEXT  --pressure-unit TEXT   (labels on the pictures)\n"
"  --json (summary on stdout)  --quiet (no progress line)\n"
"SEL: TERM[&TERM...], TERM one of  x<V  z>V  (also <=, >=)  top[=F]  bottom[=F] (within F of\n"
"     the extent along --up, 0.05)  index:0,5,7-9  nearest:X,Y,Z  all\n"
"Files: NAME_NNN.obj, NAME_NNN.vtk (step NNN; point data displacement, contact_force,\n"
"reaction, applied_force, fixed; field data pressure, volume), NAME.svg (rest and deformed),\n"
"NAME_pressure.svg, NAME_volume.svg, NAME_force.svg (with tools).\n"
"check: a file the library's OBJ loader refuses (NaN, index out of range or 0, a face of < 3\n"
"corners) is read leniently and every problem counted. repair: such a file is repaired from\n"
"the lenient reading too (out-of-range triangles dropped; NaN vertices must be fixed by hand).\n"
"Both warn of slivers (radius ratio 2r/R < 0.1), creases (normals > 60 degrees apart) and\n"
"fold-backs (> 120) with the worst triangle and edge: warnings, not problems (repair leaves them).\n"
"Exit: 0 ok, 1 the library refused or the mesh has problems (status and message printed),\n"
"2 usage error (one line, then see fiberfluid --help).\n", out);
}

static int version(void)
{
    printf("fiberfluid %s\n", fbf_version_string());
    return CLI_OK;
}

int cli_usage_error(const char *cmd, const char *message)
{
    if (cmd) fprintf(stderr, "fiberfluid %s: %s\n", cmd, message);
    else fprintf(stderr, "fiberfluid: %s\n", message);
    fputs("see fiberfluid --help\n", stderr);
    return CLI_USAGE;
}

static int usage_error(const char *message)
{
    return cli_usage_error(NULL, message);
}

static int run(int argc, char **argv)
{
    static cli_run_options o; /* large, and its selections point into it: not on the stack */
    int done, rc = cli_run_parse(argc, argv, &o, &done);
    if (rc != CLI_OK || done) return rc;
    return cli_run(&o);
}

int main(int argc, char **argv)
{
    const char *cmd = argc > 1 ? argv[1] : NULL;
    if (!cmd) return usage_error("no command");
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        cli_usage(stdout);
        return CLI_OK;
    }
    if (!strcmp(cmd, "--version")) return version();
    if (!strcmp(cmd, "run")) return run(argc - 2, argv + 2);
    if (!strcmp(cmd, "check")) return cli_check(argc - 2, argv + 2);
    if (!strcmp(cmd, "repair")) return cli_repair(argc - 2, argv + 2);
    {
        char message[CLI_MESSAGE];
        snprintf(message, sizeof message, "unknown command '%s'", cmd);
        return usage_error(message);
    }
}
