/* The state of one `fiberfluid run` (run.c), which its JSON summary (summary.c) reads. */
#ifndef FBF_CLI_RUN_STATE_H
#define FBF_CLI_RUN_STATE_H

#include "cli.h"

#define MAX_FILES 4096

typedef struct run_state {
    const cli_run_options *o;
    fbf_mesh mesh;
    fbf_body *body;
    int n, nt, tty, step, fixed_count, tool_ids[CLI_MAX_ITEMS], grab_ids[CLI_MAX_ITEMS];
    double *disp, *contact, *reaction, *target, *applied, *xyz; /* 3N each */
    double *pressure, *volume_error, *tool_force;                /* per step */
    unsigned *fixed;
    int *force_vertices, force_count;
    char name[256], *files[MAX_FILES];
    int file_count, increments, rejected;
    int blocked;          /* the last step's fbf_step_stats.tool_blocked_vertices */
    double blocked_depth; /* the largest tool_blocked_depth of the steps */
    double seconds;
    fbf_timings timings;
    /* a failure: what, its status, the library's message */
    fbf_status status;
    int exit_code;
    char what[CLI_MESSAGE], message[FBF_ERROR_SIZE];
    const char *hint; /* NULL, or what to try, in the command line's terms */
} run_state;

/* The largest |u| of the last read-out and its vertex. */
double run_max_displacement(const run_state *s, int *vertex);
/* The summary of the run (also of a failed one) as one JSON object on stdout. */
void run_summary_json(const run_state *s);

#endif
