"""Analytic check of the axisymmetric Taylor-Hood solver (patch test).

Exact solution: uniform isochoric strain u_r = -e r/2, u_z = e z, p = p0
(eps = diag(-e/2, e, -e/2) in (r, z, theta), div u = 0), stress
sigma = -p0 I + 2 mu eps.  On the h=1 dome: u prescribed on the base z=0,
traction sigma.n on the curved surface.  P2-P1 contains the exact solution,
so u, p and the base reaction pi (p0 - 2 mu e) must come out to rounding.
"""
import numpy as np
from skfem import FacetBasis, ElementVector, ElementTriP2, LinearForm, asm
from axisym import Problem, gmsh_mesh, ellipse_pts, snap_ellipse, TWO_PI, INTORDER
from common import write_csv, FEM_LINE

E_, P0 = 0.01, 0.3


def main():
    loop = [np.array([[0.0, 0.0], [1.0, 0.0]]), ellipse_pts(1, 1, np.pi / 2, 0.0),
            np.array([[0.0, 1.0], [0.0, 0.0]])]
    m = gmsh_mesh(loop, 0.1, snap=snap_ellipse(1, 1))
    P = Problem(m)
    mu = P.mu
    curved = P.facets(lambda r, z: (r > 1e-12) & (z > 1e-12))
    fb = FacetBasis(m, ElementVector(ElementTriP2()), facets=curved, intorder=INTORDER)

    @LinearForm
    def trac(v, w):
        nr, nz = w.n
        tr = (-P0 - mu * E_) * nr          # sigma_rr = -p0 + 2 mu (-e/2)
        tz = (-P0 + 2 * mu * E_) * nz      # sigma_zz = -p0 + 2 mu e
        return (tr * v.value[0] + tz * v.value[1]) * w.x[0]

    P.F[:P.nu] = asm(trac, fb)
    base = P.facets(lambda r, z: z < 1e-12)
    Dr, Dz = np.union1d(P.dofs(base, 0), P.axis_dofs()), P.dofs(base, 1)
    D = np.r_[Dr, Dz]
    x = P.ub.doflocs
    g = np.r_[-0.5 * E_ * x[0, Dr], E_ * x[1, Dz]]
    u, p, R = P.solve(D, g)
    uex = np.zeros(P.nu)
    uex[P.ir], uex[P.iz] = -0.5 * E_ * x[0, P.ir], E_ * x[1, P.iz]
    err_u = np.abs(u - uex).max() / E_
    err_p = np.abs(p - P0).max() / P0
    react = TWO_PI * R[len(Dr):].sum()
    rex = np.pi * (P0 - 2 * mu * E_)
    divtot, divrel = P.div_check(u)
    print("patch test: max|u-u_exact|/e = %.1e, max|p-p0|/p0 = %.1e, base reaction %.12f vs "
          "exact %.12f (rel %.1e), ||div u||/||grad u|| = %.1e"
          % (err_u, err_p, react, rex, abs(react / rex - 1), divrel))
    hdr = ["case: patch_test: uniform isochoric strain u_r=-e r/2, u_z=e z, p=p0 (e=%g, p0=%g) on the "
           "h=1 dome (u prescribed on the base, traction sigma.n on the curved surface)" % (E_, P0),
           FEM_LINE, "mesh: hmax = 0.1, %d triangles" % m.t.shape[1],
           "expected: exact to rounding (the solution is in the P2-P1 space)"]
    write_csv("patch_test.csv", hdr, ["quantity", "value", "exact"],
              [("max_abs_u_error_over_e", err_u, 0.0), ("max_abs_p_error_over_p0", err_p, 0.0),
               ("base_reaction_z", react, rex), ("divu_L2_over_gradu_L2", divrel, 0.0)])
    assert err_u < 1e-10 and err_p < 1e-10 and abs(react / rex - 1) < 1e-10
    return err_u, err_p, react, rex


if __name__ == "__main__":
    main()
