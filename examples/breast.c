/* The paper's breast compression study: a dome of 396 triangles on a fixed chest wall is
 * compressed by raising the acceleration toward the wall to 10 m/s^2 in n steps and released in
 * n steps. Eq. 9 measures where the vertices end; with the paper's scheme it falls about tenfold
 * per tenfold n, with fiberfluid's (exact volume, midpoint steps) about a thousandfold.
 * Usage: breast [output folder, default out]. Writes breast.svg (rest and compressed, n = 100)
 * and breast_residual.svg (Eq. 9 against n, both schemes, log-log). */
#include <fiberfluid.h>

#include "breast_study.h"
#include "svg.h"

#include <stdio.h>
#include <stdlib.h>

/* Eq. 9's residual (in %) against the increments n of each way, on log-log axes. */
static int write_residuals(const char *path, const double n[3], const double paper[3],
                           const double ours[3])
{
    svg_plot p;
    svg_plot_init(&p);
    p.title = "fiberfluid: breast compressed and released in n increments each way";
    p.xlabel = "increments n (each way)";
    p.ylabel = "Eq. 9 residual: mean |s_final - s_initial| / diagonal (%)";
    p.log_x = p.log_y = 1;
    p.series_count = 2;
    p.series[0].n = p.series[1].n = 3;
    p.series[0].x = p.series[1].x = n;
    p.series[0].y = paper, p.series[0].label = "paper (linearised volume, Euler)";
    p.series[1].y = ours, p.series[1].label = "fiberfluid (exact volume, midpoint)";
    return svg_write_plot(path, &p);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "out";
    breast_params prm = breast_default_params();
    const int steps[3] = {1, 10, 100};
    const double view[3] = {1, 2, -0.6};
    const double up[3] = {0, 0, 1};
    double residual, largest, *compressed = NULL, n[3], percent[2][3];
    char path[1024];
    fbf_mesh m;
    int k;
    printf("dome %d x %d: radius %g m, height %g m, Y %g Pa, gamma %g N/m, rho %g kg/m^3, "
           "g %g m/s^2\n", prm.segments, prm.rings, prm.radius, prm.height, prm.young,
           prm.surface_tension, prm.density, prm.gravity);
    printf("%-34s %6s %14s %18s\n", "scheme", "n", "Eq. 9 residual", "max |u| compressed");
    for (k = 0; k < 6; k++) {
        fbf_status st;
        prm.paper_scheme = k < 3;
        st = breast_study(&prm, steps[k % 3], &residual, k == 5 ? &m : NULL,
                          k == 5 ? &compressed : NULL, &largest);
        if (st != FBF_OK) {
            fprintf(stderr, "n = %d: %s\n", steps[k % 3], fbf_status_string(st));
            return 1;
        }
        n[k % 3] = steps[k % 3], percent[k >= 3][k % 3] = 100.0 * residual;
        printf("%-34s %6d %13.3g%% %16.4f m\n",
               k < 3 ? "paper (linearised volume, Euler)" : "fiberfluid (exact volume, midpoint)",
               steps[k % 3], 100.0 * residual, largest);
    }
    snprintf(path, sizeof path, "%s/breast.svg", dir);
    if (svg_write_pair(path, "fiberfluid: breast compressed toward the chest wall (n = 100)",
                       m.vertex_count, m.positions, compressed, m.triangle_count, m.triangles,
                       view, up) != 0)
        fprintf(stderr, "cannot write %s (does the folder exist?)\n", path);
    else
        printf("wrote %s\n", path);
    snprintf(path, sizeof path, "%s/breast_residual.svg", dir);
    if (write_residuals(path, n, percent[0], percent[1]) != 0)
        fprintf(stderr, "cannot write %s\n", path);
    else
        printf("wrote %s\n", path);
    fbf_mesh_free(&m);
    free(compressed);
    return 0;
}
