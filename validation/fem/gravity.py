"""Gravity cases: sphere/prolate/oblate hung from a top cap, dome on a fixed base.

Each case is solved on three meshes (hmax = 0.04, 0.02, 0.01, refined 8x at
the fixed/free junction where the stress is singular); the CSV holds the
profile on the finest mesh and on the second finest, and the header the
convergence check.
"""
import sys
import time
import numpy as np
from axisym import Problem, gmsh_mesh, ellipse_pts, snap_ellipse, rel, TWO_PI
from common import write_csv, FEM_LINE

HS = [0.04, 0.02, 0.01]


def hung(a, c, h):
    """Ellipsoid r^2/a^2 + z^2/c^2 <= 1 fixed on z >= 0.8 c, gravity -z."""
    zc = 0.8 * c
    tc = np.arccos(0.8)                       # parametric angle of the cap edge
    loop = [ellipse_pts(a, c, np.pi, np.pi / 2), ellipse_pts(a, c, np.pi / 2, tc),
            ellipse_pts(a, c, tc, 0.0), np.array([[0.0, c], [0.0, -c]])]
    m = gmsh_mesh(loop, h, refine=[(a * np.sin(tc), zc, h / 8, 0.0, 0.3)],
                  snap=snap_ellipse(a, c))
    P = Problem(m)
    P.gravity(0.0, -1.0)
    cap = P.facets(lambda r, z: (r > 1e-12) & (z > zc - 1e-9))
    D = np.unique(np.r_[P.axis_dofs(), P.dofs(cap, 0), P.dofs(cap, 1)])
    Dz = np.isin(D, P.iz)
    # surface points by parametric angle theta: r = a sin t, z = c cos t
    th = np.radians(np.arange(0, 181, 5))
    pts = np.c_[a * np.sin(th), c * np.cos(th)].T
    return P, D, Dz, th, pts


def dome(hd, h):
    """Dome r = cos(phi), z = hd sin(phi) on the fixed base z = 0; gravity +z."""
    loop = [np.array([[0.0, 0.0], [1.0, 0.0]]), ellipse_pts(1.0, hd, np.pi / 2, 0.0),
            np.array([[0.0, hd], [0.0, 0.0]])]
    m = gmsh_mesh(loop, h, refine=[(1.0, 0.0, h / 8, 0.0, 0.3)], snap=snap_ellipse(1.0, hd))
    P = Problem(m)
    P.gravity(0.0, +1.0)
    base = P.facets(lambda r, z: z < 1e-12)
    D = np.unique(np.r_[P.axis_dofs(), P.dofs(base, 0), P.dofs(base, 1)])
    Dz = np.isin(D, P.iz)
    ph = np.radians(np.arange(0, 91, 5))
    pts = np.c_[np.cos(ph), hd * np.sin(ph)].T
    return P, D, Dz, ph, pts


def main(which=None):
    cases = {
        "sphere_hung": (1.0, 1.0),
        "prolate_hung": (0.8, 1.5625),
        "oblate_hung": (1.25, 0.64),
    }
    out = {}
    for name, (a, c) in cases.items():
        if which and name not in which:
            continue
        build = lambda h, a=a, c=c: hung(a, c, h)
        desc = ("ellipsoid (r/a)^2+(z/c)^2<=1, a=%g, c=%g; u=0 on the surface cap z >= 0.8c; "
                "gravity along -z, rho g = 1" % (a, c))
        ang = ("theta = parametric polar angle from +z, surface point r0 = a sin(theta), "
               "z0 = c cos(theta)")
        out[name] = _run(name, build, (0.0, -c), 4 * np.pi / 3, desc, ang)
    for hd in (1.0, 0.6):
        name = "dome_gravity_h%g" % hd
        if which and "dome_gravity" not in which and name not in which:
            continue
        build = lambda h, hd=hd: dome(hd, h)
        desc = ("dome: base disc z=0, r<=1 fixed (u=0); curved surface r=cos(phi), z=h sin(phi), "
                "h=%g; gravity along +z (away from the base), rho g = 1" % hd)
        ang = "phi from the base rim (0) to the apex (90): r0 = cos(phi), z0 = h sin(phi)"
        out[name] = _run(name, build, (0.0, hd), 2 * np.pi * hd / 3, desc, ang)
    return out


def _run(name, build, key_pt, weight, desc, angle_desc):
    res = []
    for h in HS:
        t0 = time.time()
        P, D, Dz, ang, pts = build(h)
        u, p, R = P.solve(D, np.zeros(len(D)))
        ur, uz = P.values(u, pts)
        kr, kz = P.values(u, np.array(key_pt)[:, None])
        react = TWO_PI * R[Dz].sum()                # z force the support exerts on the body
        divtot, divrel = P.div_check(u)
        res.append(dict(h=h, ang=ang, pts=pts, ur=ur, uz=uz, kr=kr[0], kz=kz[0], react=react,
                        vol=P.volume(), divtot=divtot, divrel=divrel,
                        ntri=P.m.t.shape[1], ndof=P.K.shape[0]))
        r = res[-1]
        print("%-17s h=%.3f tri=%6d dofs=%6d  key u_z=%.7f  reaction=%+.6f  mesh weight=%.6f"
              "  int div u=%.0e  |div|/|grad|=%.0e  (%.1fs)"
              % (name, h, r["ntri"], r["ndof"], r["kz"], r["react"], r["vol"], divtot, divrel,
                 time.time() - t0), flush=True)
    f, c = res[-1], res[-2]
    prof_rel = np.max(np.abs(f["uz"] - c["uz"])) / np.max(np.abs(f["uz"]))
    hdr = ["case: %s: %s" % (name, desc), FEM_LINE,
           "meshes: hmax = %s, hmin = hmax/8 at the fixed/free junction (stress singularity); "
           "triangles %s; dofs %s" % (HS, [r["ntri"] for r in res], [r["ndof"] for r in res]),
           "KEY (r,z)=(%g,%g): u_z = %s on these meshes; two finest differ by %.2e relative"
           % (key_pt[0], key_pt[1], ", ".join("%.7f" % r["kz"] for r in res), rel(f["kz"], c["kz"])),
           "key point u_r = %.1e (on the axis, must be 0)" % f["kr"],
           "CHECK reaction: support force along z = %s; weight of the exact body = %.7f, of the "
           "polygonal mesh = %.7f; |reaction|/mesh weight - 1 = %.1e"
           % (", ".join("%+.7f" % r["react"] for r in res), weight, f["vol"],
              abs(f["react"]) / f["vol"] - 1),
           "CHECK incompressibility: 2 pi int div(u) r dr dz = %.1e; ||div u||_L2/||grad u||_L2 = %s "
           "(Taylor-Hood: div u = 0 weakly against P1; the L2 ratio falls with h)"
           % (f["divtot"], ", ".join("%.1e" % r["divrel"] for r in res)),
           "profile: %s; u_r,u_z on the finest mesh (hmax=%g), *_coarse on hmax=%g; "
           "max|u_z diff|/max|u_z| = %.2e" % (angle_desc, f["h"], c["h"], prof_rel),
           "units: lengths R, displacements rho g R^2/E (E = rho g = R = 1)"]
    cols = ["angle_deg", "r0", "z0", "u_r", "u_z", "u_r_coarse", "u_z_coarse"]
    rows = [(np.degrees(f["ang"][i]), f["pts"][0, i], f["pts"][1, i], f["ur"][i], f["uz"][i],
             c["ur"][i], c["uz"][i]) for i in range(len(f["ang"]))]
    write_csv(name + ".csv", hdr, cols, rows)
    return dict(kz=[r["kz"] for r in res], react=f["react"], weight=weight, prof_rel=prof_rel)


if __name__ == "__main__":
    main(sys.argv[1:] or None)
