"""Contact cases: dome pressed by a flat paddle; sphere squeezed between two plates.

Rigid frictionless planes, Signorini conditions on the reference geometry
(point at z0 with displacement u_z touches when z0 + u_z >= plate), solved by
an active set on the u_z dofs of the curved surface (Problem.contact).
Meshes are graded at the contact: size a_est/N within 1.5 a_est of the
pole, growing with slope 0.25 to hmax = 0.05.  Level 0 (N=15) uses a
guessed a_est; levels 1, 2 (N=30, 60) use the contact radius of level 0.
"""
import sys
import time
import numpy as np
from axisym import Problem, gmsh_mesh, ellipse_pts, snap_ellipse, rel, TWO_PI
from common import write_csv, FEM_LINE

DELTAS = [0.02, 0.05, 0.1, 0.15, 0.2]
NS = [15, 30, 60]
HMAX = 0.05


def build(case, a_est, N):
    hc = a_est / N
    if case == "sphere_plates":      # upper half of the unit sphere, symmetry plane z = 0
        loop = [np.array([[0.0, 0.0], [1.0, 0.0]]), ellipse_pts(1, 1, np.pi / 2, 0.0),
                np.array([[0.0, 1.0], [0.0, 0.0]])]
        refine = [(0.0, 1.0, hc, 1.5 * a_est, 0.25)]
    else:                            # dome h = 1 on the fixed base z = 0
        loop = [np.array([[0.0, 0.0], [1.0, 0.0]]), ellipse_pts(1, 1, np.pi / 2, 0.0),
                np.array([[0.0, 1.0], [0.0, 0.0]])]
        refine = [(0.0, 1.0, hc, 1.5 * a_est, 0.25), (1.0, 0.0, HMAX / 8, 0.0, 0.3)]
    m = gmsh_mesh(loop, HMAX, refine=refine, snap=snap_ellipse(1, 1))
    P = Problem(m)
    flat = P.facets(lambda r, z: z < 1e-12)
    curved = P.facets(lambda r, z: (r > 1e-12) & (z > 1e-12))
    if case == "sphere_plates":
        D0 = np.unique(np.r_[P.axis_dofs(), P.dofs(flat, 1)])        # u_z = 0 on z = 0
    else:
        D0 = np.unique(np.r_[P.axis_dofs(), P.dofs(flat, 0), P.dofs(flat, 1)])
    cand = P.dofs(curved, 1)
    flatz = np.isin(D0, P.dofs(flat, 1))
    return P, D0, cand, flatz, hc


def solve(case, delta, a_est, N, a_prev=None):
    P, D0, cand, flatz, hc = build(case, a_est, N)
    zp = 1.0 - (delta / 2 if case == "sphere_plates" else delta)
    act0 = None
    if a_prev is not None:
        rc = P.ub.doflocs[0, cand]
        act0 = (rc <= a_prev) & (P.ub.doflocs[1, cand] > 0.5)
    res = P.contact(D0, np.zeros(len(D0)), cand, zp, sign=-1, active=act0)
    rc = P.ub.doflocs[0, cand]
    act = res["active"]
    a_lo = rc[act].max()
    a_hi = rc[(~act) & (rc > a_lo) & (P.ub.doflocs[1, cand] > 0.5)].min()
    u = res["u"]
    gap = zp - (P.ub.doflocs[1, cand] + u[cand])
    R0 = TWO_PI * res["R"][:len(D0)][flatz].sum()       # force on the flat face
    divtot, divrel = P.div_check(res["u"])
    # contact edge from the gap just outside: Hertz-like gap ~ (r - a)^(3/2)
    top = (~act) & (rc > a_lo) & (P.ub.doflocs[1, cand] > 0.5)
    o = np.argsort(rc[top])[:2]
    (r1, r2), (g1, g2) = rc[top][o], gap[top][o]
    k = (g1 / g2) ** (2.0 / 3.0)
    a_fit = (r1 - k * r2) / (1 - k)
    a = a_fit if a_lo <= a_fit <= a_hi else 0.5 * (a_lo + a_hi)
    return dict(F=res["force"], a=a, a_mid=0.5 * (a_lo + a_hi), a_lo=a_lo, a_hi=a_hi, R0=R0,
                it=res["it"], hist=res["hist"], hc=hc, ntri=P.m.t.shape[1], ndof=P.K.shape[0],
                divtot=divtot, mingap=gap.min(), maxlam=(res["lam"][act]).max())


def _extrap(F, hertz):
    x = np.sqrt(np.array(DELTAS[:2]) / 2)
    y = F[:2] / np.array([hertz(d) for d in DELTAS[:2]])
    return y[0] - x[0] * (y[1] - y[0]) / (x[1] - x[0])


def run(case):
    hertz = lambda d: (4.0 / 3.0) * (4.0 / 3.0) * (d / 2) ** 1.5
    rows, out = [], []
    for delta in DELTAS:
        guess = np.sqrt(delta / 2) if case == "sphere_plates" else 1.2 * np.sqrt(delta)
        lv = []
        for k, N in enumerate(NS):
            t0 = time.time()
            a_est = guess if k == 0 else lv[0]["a"]
            r = solve(case, delta, a_est, N, a_prev=None if k == 0 else lv[-1]["a"])
            lv.append(r)
            print("%-13s delta=%.2f N=%2d hc=%.5f tri=%6d dofs=%6d  F=%.7f  a=%.5f (%.5f..%.5f)"
                  "  flat-face force=%.7f  iters=%d %s  min gap=%.0e  (%.1fs)"
                  % (case, delta, N, r["hc"], r["ntri"], r["ndof"], r["F"], r["a"], r["a_lo"],
                     r["a_hi"], r["R0"], r["it"], r["hist"], r["mingap"], time.time() - t0),
                  flush=True)
        out.append(lv)
    hdr_levels = []
    for i, d in enumerate(DELTAS):
        lv = out[i]
        hdr_levels.append("delta=%g: F on N=%s: %s (two finest differ %.2e); a: %s (differ %.2e); "
                          "force on the flat face (equilibrium check) %.7f; active-set iterations %s"
                          % (d, NS, ", ".join("%.7f" % r["F"] for r in lv), rel(lv[-1]["F"], lv[-2]["F"]),
                             ", ".join("%.5f" % r["a"] for r in lv), rel(lv[-1]["a"], lv[-2]["a"]),
                             lv[-1]["R0"], [r["it"] for r in lv]))
    F = np.array([lv[-1]["F"] for lv in out])
    Fc = np.array([lv[-2]["F"] for lv in out])
    dl = np.array(DELTAS)
    expo = np.diff(np.log(F)) / np.diff(np.log(dl))
    expo_c = np.diff(np.log(Fc)) / np.diff(np.log(dl))
    for i, d in enumerate(DELTAS):
        lv = out[i]
        row = [d, F[i], lv[-1]["a"], lv[-1]["a_hi"] - lv[-1]["a_lo"],
               expo[i - 1] if i else float("nan"), np.sqrt(dl[i - 1] * d) if i else float("nan"),
               Fc[i], lv[-2]["a"], rel(F[i], Fc[i])]
        if case == "sphere_plates":
            row += [hertz(d), F[i] / hertz(d), np.sqrt(d / 2)]
        rows.append(row)
    cols = ["delta", "F", "a", "a_bracket", "dlnF_dlndelta", "delta_mid", "F_coarse", "a_coarse",
            "F_reldiff"]
    if case == "sphere_plates":
        cols += ["F_Hertz", "F_over_Hertz", "a_Hertz"]
        desc = ("unit sphere between rigid frictionless plates z = +-(1 - delta/2) (total approach "
                "delta), no gravity; upper half modelled with u_z = 0 on z = 0; F = force on one plate")
        hz = ("Hertz: F_Hertz = (4/3) E* sqrt(R) (delta/2)^1.5 with E* = E/(1-nu^2) = 4/3; "
              "a_Hertz = sqrt(R delta/2); F/F_Hertz at delta=%g: %.4f; F/F_Hertz is linear in "
              "sqrt(delta/2) ~ a/R (finite-sphere correction): extrapolated from the two smallest "
              "delta to delta -> 0: %.4f" % (DELTAS[0], F[0] / hertz(DELTAS[0]), _extrap(F, hertz)))
    else:
        desc = ("dome r=cos(phi), z=sin(phi) (h=1) on the fixed base z=0 (u=0), no gravity; rigid "
                "frictionless paddle z = h - delta (normal -z) pressed on the apex; F = paddle force")
        hz = "no analytic reference"
    hdr = ["case: %s: %s" % (case, desc), FEM_LINE,
           "contact: Signorini on the reference geometry (z0 + u_z <= plate), frictionless, active "
           "set on the P2 u_z dofs of the curved surface (active: u_z = plate - z0, u_r free; drop "
           "dofs with tensile reaction, add dofs that penetrate; until the set repeats)",
           "meshes: graded at the pole: size a_est/N within 1.5 a_est, slope 0.25, up to hmax=%g; "
           "N = %s; a_est from the N=%d solution" % (HMAX, NS, NS[0]),
           "a = contact edge from the gaps g1, g2 of the first two free surface dofs outside the "
           "active set, assuming g ~ (r - a)^1.5 (Hertz), kept if inside the bracket [outermost "
           "active dof, next dof] (else the bracket midpoint); a_bracket = the bracket width; dlnF_dlndelta between this delta and the previous one (at delta_mid)",
           "F_coarse, a_coarse: on N=%d; F_reldiff = |F - F_coarse|/F" % NS[-2],
           "exponent on N=%d: %s" % (NS[-2], ", ".join("%.4f" % e for e in expo_c)),
           hz,
           "CHECK incompressibility: 2 pi int div u r dr dz = %.1e (finest, delta=%g)"
           % (out[-1][-1]["divtot"], DELTAS[-1]),
           "units: F in E R^2, lengths in R"] + hdr_levels
    write_csv(case + ".csv", hdr, cols, rows)
    return out, expo


def main(which=None):
    res = {}
    for case in ("sphere_plates", "dome_paddle"):
        if which and case not in which:
            continue
        res[case] = run(case)
    return res


if __name__ == "__main__":
    main(sys.argv[1:] or None)
