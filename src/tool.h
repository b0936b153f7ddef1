/* Rigid tools (fiberfluid.h, "Rigid tools"): shapes, poses and the signed distance of a point to
 * a tool. Closed forms for the analytic shapes; libccd GJK + EPA for hulls and host support
 * functions, every libccd answer checked with a fallback (docs/contact.md, "Distance queries":
 * MPR's depth is not the minimum, EPA fails on some curved cases). */
#ifndef FBF_TOOL_H
#define FBF_TOOL_H

#include "fiberfluid.h"

#include <stddef.h>

typedef struct fbf__tool {
    int used;                   /* the slot holds a tool */
    fbf_tool_def def;           /* points -> the copy below */
    double *points;             /* HULL: 3 * point_count, owned */
    double size;                /* a length of the shape (its largest extent; 1 for a plane) */
    double target_pos[3], target_rot[4];   /* the pose to reach over the next step */
    double pos[3], rot[4], R[9];           /* the pose of the increment being solved */
    /* the pose the last step reached and what it did there are the body's state
     * (fbf__tool_state, src/state.h) */
} fbf__tool;

/* FBF_OK, or what is wrong with def (message in err). */
fbf_status fbf__tool_check(const fbf_tool_def *def, char *err, size_t size);
/* A quaternion (x, y, z, w) that is finite and of unit norm to 1e-6. */
int fbf__quat_ok(const double q[4]);
/* R (row-major) of the unit quaternion q = (x, y, z, w), normalised first. */
void fbf__quat_matrix(const double q[4], double R[9]);
/* The tool's pose for an increment ending at fraction f of the way from the applied pose to the
 * target (positions interpolated, rotations by slerp); f = 1 is the target exactly. */
void fbf__tool_pose_at(fbf__tool *t, const double applied_pos[3], const double applied_rot[4],
                       double f);
/* A point into the tool's frame at its current pose, q = R^T (x - pos), and back, x = R q + pos. */
void fbf__tool_to_frame(const fbf__tool *t, const double x[3], double q[3]);
void fbf__tool_from_frame(const fbf__tool *t, const double q[3], double x[3]);

/* phi: the signed distance from x (body coordinates) to the tool's surface at its current pose
 * (> 0 outside), n: the outward unit normal of the tool at the nearest surface point. margin:
 * for the libccd shapes, distances above it are not computed (*phi = INFINITY). FBF_E_NOMEM
 * (libccd's EPA allocates), FBF_E_NOT_FINITE (a support function returned NaN, or no method
 * gave a finite answer). */
fbf_status fbf__tool_distance(const fbf__tool *t, const double x[3], double margin, double *phi,
                              double n[3]);

#endif
