/* The state of one `fiberfluid run` (run.c), which its JSON summary (summary.c) reads. */
#ifndef FBF_CLI_RUN_STATE_H
#define FBF_CLI_RUN_STATE_H

#include "cli.h"

typedef struct run_state {
    const cli_run_options *o;
    fbf_mesh mesh;
    fbf_body *body;
    int n, nt, tty, step, fixed_count, tool_ids[CLI_MAX_ITEMS], grab_ids[CLI_MAX_ITEMS];
    double *disp, *contact, *reaction, *target, *applied, *xyz; /* 3N each */
    double *pressure, *volume_error, *tool_force;                /* per step */
    unsigned *fixed;
    int *force_vertices, force_count;
    char name[CLI_NAME_MAX + 1];
    size_t name_length; /* the name's whole length (name holds it when it fits) */
    char **files;       /* the files written, in order (the JSON's "files") */
    int file_count, file_capacity, files_unlisted; /* unlisted: no memory to list them */
    int increments, rejected;
    int blocked;          /* the last step's fbf_step_stats.tool_blocked_vertices */
    double blocked_depth; /* the largest tool_blocked_depth of the steps */
    double seconds;
    /* the history (history.c): row s after step s, HISTORY_COLUMNS + 7 per tool doubles */
    double *history, *tool_start; /* tool_start: each tool's position at step 0 */
    int history_rows;
    cli_pvd_entry *pvd;           /* the frames written to the .pvd (body and tools) */
    int pvd_count, pvd_capacity;
    double *magnitude, *tool_xyz; /* |u| per vertex; a tool's surface (CLI_TOOL_MAX_...) */
    int *tool_triangles;
    fbf_timings timings;
    /* the run's failure (the first: a later one only goes into also): what, its status, the
     * library's message */
    fbf_status status;
    int exit_code;
    char what[CLI_MESSAGE], message[FBF_ERROR_SIZE];
    const char *hint; /* NULL, or what to try, in the command line's terms */
    char *hint_text;  /* malloc'ed (the repair hint) */
    char also[2 * CLI_MESSAGE]; /* failures after the first (a .pvd, the --csv), "; " between */
} run_state;

#define HISTORY_COLUMNS 5 /* load, pressure, volume, volume_ratio, max_u */
#define HISTORY_TOOL_COLUMNS 7 /* travel, fx, fy, fz, force, area, active */
int history_width(const run_state *s);
/* Records row `step` (the history schema, notes in docs/cli.md); 0, or -1 with s's failure. */
int history_record(run_state *s, int step);
/* The time of frame `step` in the .pvd: the first moving tool's travel, else the load. */
double history_time(const run_state *s, int step);
void history_json(cli_json *j, const run_state *s);
/* The history as CSV (the same columns and numbers); 0 on success. */
int history_csv(const run_state *s, const char *path);
void inputs_json(cli_json *j, const run_state *s);

/* run.c: a failure (what, its status, the library's message; returns CLI_REFUSED, or the exit
 * code of an earlier failure, which it keeps: this one then goes into s->also) and a file
 * written (listed in the summary). */
int run_refused(run_state *s, const char *what, fbf_status st, const char *message);
/* A file that could not be written: run_refused with FBF_E_IO and errno's text. */
int run_write_failed(run_state *s, const char *path);
void run_wrote(const char *path, void *user);
/* path (CLI_PATH bytes) = the printf of format: 0, or run_refused (FBF_E_IO) when it does not
 * fit: never a cut path. (cli_run refuses beforehand an --out and a --name that would not fit.) */
int run_path(run_state *s, char *path, const char *format, ...);
/* frames.c: the body's and each tool's VTK files of step `step`; the .pvd of the frames written
 * (NAME.pvd, and NAME_vtu.pvd when both .vtp and .vtu are). 0, or s's exit code. */
int run_write_vtk_files(run_state *s, int step);
int run_write_pvds(run_state *s);

/* The largest |u| of the last read-out and its vertex. */
double run_max_displacement(const run_state *s, int *vertex);
/* The summary of the run (also of a failed one) as one JSON object on stdout. */
void run_summary_json(const run_state *s);

#endif
