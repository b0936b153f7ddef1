/* fiberfluid: the command line. `fiberfluid run|check|repair ...`, --help, --version.
 * Exit codes: 0 ok, 1 the library refused (or a mesh has problems), 2 usage error. */
#include "cli.h"

#include <stdio.h>
#include <string.h>

void cli_usage(FILE *out)
{
    fputs(
"usage: fiberfluid run --mesh FILE.obj [options]     simulate; write VTK (.vtp + .pvd), OBJ,\n"
"                                                    SVG, and with --json/--csv the history\n"
"       fiberfluid check FILE.obj [--tolerance T] [--json]   list the mesh's problems\n"
"       fiberfluid repair IN.obj OUT.obj [--tolerance T] [--json]   fix what can be fixed\n"
"       fiberfluid --help | --version | CMD --help | help CMD\n"
"\n"
"Each command's options and examples: fiberfluid run --help, fiberfluid check --help,\n"
"fiberfluid repair --help. The files and the JSON/CSV layout: docs/cli.md.\n"
"Quick start (liver2 hung by its top under gravity, 10 load steps):\n"
"  fiberfluid run --mesh liver2.obj --fix 'z>15.6' --gravity 0,0,-10 --steps 10 --out out\n"
"Exit: 0 ok, 1 the library refused or the mesh has problems (status and message printed),\n"
"2 usage error (one line, then where to read the usage).\n", out);
}

static void run_usage(FILE *out)
{
    fputs(
"usage: fiberfluid run --mesh FILE.obj [options]\n"
"The loads below are reached at the end of --steps equal steps (step s applies s/steps of\n"
"each), each solved in --increments increments; output after every --every steps.\n"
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
"  --format vtp|vtu|vtk[,...] [vtp]  the VTK files of each frame: vtp XML PolyData (ParaView,\n"
"                        PyVista), vtu XML UnstructuredGrid (also meshio, which reads no .vtp),\n"
"                        vtk legacy ASCII (meshio too); --vtk-legacy adds vtk\n"
"  --up x|y|z [z] (top/bottom, pictures)  --view VX,VY,VZ (camera direction)\n"
"  --units TEXT  --force-unit TEXT  --pressure-unit TEXT   (labels; recorded in --json)\n"
"  --json (summary, inputs and per-step history on stdout)  --csv FILE (the history)\n"
"  --quiet (no progress line)\n", out);
    fputs(
"SEL: TERM[&TERM...], TERM one of  x<V  z>V  (also <=, >=)  top[=F]  bottom[=F] (within F of\n"
"     the extent along --up, 0.05)  index:0,5,7-9  nearest:X,Y,Z  all\n"
"Files in --out, NNN the step: NAME_NNN.vtp (point data displacement, displacement_magnitude,\n"
"contact_force, reaction, applied_force, fixed; field data pressure, volume, rest_volume,\n"
"volume_ratio, load, time, step, steps), NAME_toolT_NNN.vtp (tool T's surface; field data\n"
"force, area, active_vertices, travel), NAME.pvd (the frames; time = the load step/steps, or\n"
"the first moving tool's travel), NAME_NNN.obj, NAME.svg (rest and deformed),\n"
"NAME_pressure.svg, NAME_volume.svg, NAME_force.svg (with tools). Layouts: docs/cli.md.\n"
"Examples:\n"
"  hang liver2 by its top under gravity, the history as CSV:\n"
"    fiberfluid run --mesh liver2.obj --fix 'z>15.6' --young 30 --gravity 0,0,-10 \\\n"
"        --steps 10 --csv out/hang.csv --out out/hang\n"
"  squeeze it between two plates, the upper one moved down 0.3, a frame every 3 steps:\n"
"    fiberfluid run --mesh liver2.obj --young 30 --fix 'nearest:0,0,15:xy' \\\n"
"        --tool plane:z=min --tool plane:z=max+0.01 --tool-move 0,0,-0.3 \\\n"
"        --steps 6 --every 3 --json --out out/squeeze > out/squeeze.json\n"
"  probe it with a sphere of radius 0.3 pushed 0.2 into its side, the bottom held, the\n"
"  legacy .vtk too:\n"
"    fiberfluid run --mesh liver2.obj --young 30 --fix bottom \\\n"
"        --tool 'sphere:center=-0.3,-1.41,14.97,radius=0.3,move=0,0.2,0' --steps 4 \\\n"
"        --format vtp,vtk --json --out out/probe > out/probe.json\n", out);
}

static void check_usage(FILE *out)
{
    fputs(
"usage: fiberfluid check FILE.obj [--tolerance T] [--json]\n"
"Lists the mesh's problems (the library's fbf_mesh_check: open or repeated edges, inward or\n"
"degenerate triangles, unused vertices, ...); exit 1 if it has any. A file the library's OBJ\n"
"loader refuses (NaN, an index out of range or 0, a face of < 3 corners) is read leniently and\n"
"every problem counted. Warns of slivers (radius ratio 2r/R < 0.1), creases (normals > 60\n"
"degrees apart) and fold-backs (> 120) with the worst triangle and edge: warnings, not problems.\n"
"  --tolerance T   vertices closer than T count as one (0: exact)\n"
"  --json          the report as one JSON object on stdout\n"
"Example:\n"
"  fiberfluid check liver.obj            (42 unused vertices: exit 1)\n"
"  fiberfluid check --json liver2.obj    (valid: exit 0)\n", out);
}

static void repair_usage(FILE *out)
{
    fputs(
"usage: fiberfluid repair IN.obj OUT.obj [--tolerance T] [--json]\n"
"Writes OUT.obj repaired as far as it can be (triangles naming a vertex out of range, one\n"
"vertex twice or another's vertices dropped, vertices within T merged, unused vertices\n"
"dropped, faces oriented consistently and outward) and says what is left (holes, non-manifold\n"
"edges, NaN vertices still used: fix them by hand); exit 1 when the result is still not a\n"
"valid body. Slivers and creases are warnings: left as they are.\n"
"  --tolerance T   merge vertices closer than T (0: exact duplicates only)\n"
"  --json          the report as one JSON object on stdout\n"
"Example (a mesh `fiberfluid run` refused):\n"
"  fiberfluid repair liver.obj liver-fixed.obj && fiberfluid run --mesh liver-fixed.obj ...\n",
          out);
}

int cli_command_usage(const char *cmd, FILE *out)
{
    if (!cmd) return cli_usage(out), 0;
    if (!strcmp(cmd, "run")) return run_usage(out), 0;
    if (!strcmp(cmd, "check")) return check_usage(out), 0;
    if (!strcmp(cmd, "repair")) return repair_usage(out), 0;
    return -1;
}

static int version(void)
{
    printf("fiberfluid %s\n", fbf_version_string());
    return CLI_OK;
}

int cli_usage_error(const char *cmd, const char *message)
{
    if (cmd) fprintf(stderr, "fiberfluid %s: %s\nsee fiberfluid %s --help\n", cmd, message, cmd);
    else fprintf(stderr, "fiberfluid: %s\nsee fiberfluid --help\n", message);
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
        if (argc > 2 && cli_command_usage(argv[2], stdout)) {
            char message[CLI_MESSAGE];
            snprintf(message, sizeof message, "help: no command '%.200s' (run, check, repair)",
                     argv[2]);
            return usage_error(message);
        }
        if (argc <= 2) cli_usage(stdout);
        return CLI_OK;
    }
    if (!strcmp(cmd, "--version")) return version();
    if (!strcmp(cmd, "run")) return run(argc - 2, argv + 2);
    if (!strcmp(cmd, "check")) return cli_check(argc - 2, argv + 2);
    if (!strcmp(cmd, "repair")) return cli_repair(argc - 2, argv + 2);
    {
        static const char *const names[] = {"run", "check", "repair", "help"};
        const char *near = cli_nearest(cmd, strlen(cmd), names, 4);
        char message[CLI_MESSAGE];
        if (near)
            snprintf(message, sizeof message, "unknown command '%.200s'; did you mean %s?", cmd,
                     near);
        else snprintf(message, sizeof message, "unknown command '%.200s' (run, check, repair)",
                      cmd);
        return usage_error(message);
    }
}
