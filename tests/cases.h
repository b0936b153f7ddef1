/* The paper's cases, run through the paper layer, for the tests that compare against them. */
#ifndef FBF_TEST_CASES_H
#define FBF_TEST_CASES_H

#include "fiberfluid/paper.h"

/* The paper's sphere (docs/method.md, "The paper's numbers"): icosphere(2), cap z >= 0.8 fixed,
 * Y = gamma = 3, rho = 1, gravity -z raised by 1 per step for `gravity_steps` steps, linear mode
 * (LU once). */
typedef struct sphere_run {
    int N;
    double positions[3 * 162];   /* 0-based x y z after the steps */
    double rest[3 * 162];
    int fixed[162];              /* 0-based vertex is in the cap */
    double pressure;             /* accumulated P */
    double worst_volume_row;     /* max over steps of |sum S_i . du_i| / sum |S_i| |du_i| */
} sphere_run;

void run_paper_sphere(int gravity_steps, sphere_run *out);
/* The same with nonlinear = 1: the matrix of the current shape assembled and factored anew at
 * every step (the paper's nonlinear loop; its FBF_MODE_NONLINEAR). */
void run_paper_sphere_mode(int gravity_steps, int nonlinear, sphere_run *out);

/* The paper's rectangle (docs/method.md; 2D, 1-based): corners 1 (-15,-20), 2 (15,-20), 3 (15,20),
 * 4 (-15,20), counter-clockwise edges, Y = 360, lower left fixed in x and y, lower right in y,
 * 1680 up on both upper corners. Initialises *p (free with fbf_paper_free). */
void paper_rectangle(fbf_paper *p);

#endif
