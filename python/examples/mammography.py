"""Mammographic compression: the force-thickness curve of a breast pressed by a paddle.

The Python version of examples/mammography.c (read its header comment for the physics): the
breast study's dome (200 vertices, radius and height 7 cm) stands on the chest wall, its flat
base z = 0 fixed; a paddle, a rigid plane turned 180 degrees about x (quaternion (1, 0, 0, 0), solid
where z >= h), starts 1 % of the height above the apex and is lowered in 20 steps of 4
increments to half the height. Material: Y = 800 Pa, gamma = 0, rho = 1000 kg/m^3, SI units, no
gravity; nonlinear mode (the matrix of the current shape every increment), with linear mode (the
rest shape's matrix) for comparison. Each step is checked as the C example checks it: the force
grows, no vertex is above the paddle, the volume is kept and the chest wall holds the paddle.

    python examples/mammography.py [output folder, default out]

writes mammography_force.png (the curves and the shape at rest and compressed) and
mammography.obj (the compressed shape), and prints the table of the C example.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import List, Tuple

import numpy as np

import fiberfluid as ff

SEGMENTS, RINGS, RADIUS, HEIGHT = 18, 6, 0.07, 0.07
YOUNG, GAMMA, DENSITY = 800.0, 0.0, 1000.0
STEPS, INCREMENTS, GAP = 20, 4, 0.01
PADDLE = [1.0, 0.0, 0.0, 0.0]  # 180 degrees about x: solid where z >= h


@dataclass
class Row:
    thickness: float
    force: float
    area: float
    mean_pressure: float
    fluid_pressure: float
    volume_change: float
    active: int


def press(mesh: ff.Mesh, mode: str) -> Tuple[List[Row], np.ndarray]:
    """Lowers the paddle step by step; returns the rows (the start first) and the final shape."""
    rows = [Row(HEIGHT * (1 + GAP), 0.0, 0.0, 0.0, 0.0, 0.0, 0)]
    with ff.Body(mesh, young=YOUNG, surface_tension=GAMMA, density=DENSITY, mode=mode) as body:
        body.fix(mesh.positions[:, 2] == 0.0)  # the chest wall
        paddle = body.add_tool("plane", rotation=PADDLE, position=[0, 0, rows[0].thickness])
        v0 = body.rest_volume
        for k in range(1, STEPS + 1):
            h = HEIGHT * (1 - 0.5 * k / STEPS)
            paddle.set_pose([0, 0, h], PADDLE)
            body.step(INCREMENTS)
            c = paddle.contact
            xyz = body.positions
            wall = body.reactions[:, 2].sum()
            r = Row(h, c.force[2], c.area, c.mean_pressure, body.pressure, body.volume / v0 - 1,
                    c.active_vertices)
            if not (r.force > rows[-1].force and xyz[:, 2].max() <= h + 1e-9 * HEIGHT
                    and abs(r.volume_change) <= 1e-10 and abs(wall + r.force) <= 1e-9 * r.force):
                raise SystemExit(f"step {k} is not physical: force {r.force} N after "
                                 f"{rows[-1].force} N, top {xyz[:, 2].max() - h} m above the "
                                 f"paddle, V/V0 - 1 = {r.volume_change}, chest wall {wall} N")
            rows.append(r)
        return rows, body.positions


def side_profile(xyz: np.ndarray, mesh: ff.Mesh) -> Tuple[np.ndarray, np.ndarray]:
    """The outline in the x-z plane, axisymmetric: for each ring of the dome (rim to apex, by its
    rest height) the mean radius and height of its vertices now, mirrored about the axis."""
    rest = mesh.positions
    on_dome = np.abs(np.hypot(np.hypot(rest[:, 0], rest[:, 1]), rest[:, 2]) - RADIUS) < 1e-9 * RADIUS
    ring = np.round(rest[:, 2] / HEIGHT * 1e9).astype(np.int64)
    radius = np.hypot(xyz[:, 0], xyz[:, 1])
    rs, zs = [], []
    for key in np.unique(ring[on_dome]):  # ascending rest height
        sel = on_dome & (ring == key)
        rs.append(radius[sel].mean())
        zs.append(xyz[sel, 2].mean())
    rs, zs = np.array(rs), np.array(zs)
    return np.concatenate([-rs, rs[::-1]]), np.concatenate([zs, zs[::-1]])


def plot(out: Path, mesh: ff.Mesh, rows: List[Row], linear: List[Row], compressed: np.ndarray) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.array([1000 * r.thickness for r in rows])
    f = np.array([r.force for r in rows])
    fl = np.array([r.force for r in linear])
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12.5, 5.0), gridspec_kw={"width_ratios": [1.25, 1]})
    ax.plot(t, f, "o-", color="#c0392b", lw=2.2, ms=5, label="nonlinear (current shape)")
    ax.plot(t, fl, "s--", color="#2c3e50", lw=1.6, ms=4, alpha=0.85, label="linear (rest shape)")
    for k, pct, dx in ((STEPS // 2, 25, -14), (STEPS, 50, -22)):
        ax.annotate(f"{f[k]:.2f} N at {pct} %", (t[k], f[k]), xytext=(dx, 10),
                    textcoords="offset points", fontsize=10, color="#c0392b", ha="right",
                    va="bottom" if k < STEPS else "center",
                    arrowprops=dict(arrowstyle="-", color="#c0392b", lw=0.8))
    ax.set_ylim(-0.1, 1.12 * f.max())
    ax.invert_xaxis()
    ax.set_xlabel("breast thickness (paddle height above the chest wall) [mm]")
    ax.set_ylabel("paddle force [N]")
    ax.set_title("Paddle force against thickness")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", frameon=False)
    sec = ax.secondary_xaxis("top", functions=(lambda mm: 100 * (1 - mm / (1000 * HEIGHT)),
                                               lambda c: 1000 * HEIGHT * (1 - c / 100)))
    sec.set_xlabel("compression [%]")

    for xyz, style, fill, label in (
            (mesh.positions, dict(color="#7f8c8d", ls="--", lw=1.6), None, "at rest"),
            (compressed, dict(color="#c0392b", lw=2.2), "#f5b7b1", "compressed to 50 %")):
        x, z = side_profile(xyz, mesh)
        if fill:
            ax2.fill(1000 * x, 1000 * z, color=fill, alpha=0.6, lw=0)
        ax2.plot(1000 * x, 1000 * z, label=label, **style)
    h = 1000 * rows[-1].thickness
    ax2.axhspan(h, h + 7, color="#34495e", alpha=0.25, lw=0)
    ax2.axhline(h, color="#34495e", lw=2)
    ax2.text(-97, h + 3.5, "paddle", ha="left", va="center", fontsize=10, color="#2c3e50")
    ax2.axhspan(-7, 0, color="#e9b384", alpha=0.5, lw=0)
    ax2.text(0, -3.5, "chest wall (base fixed)", ha="center", va="center", fontsize=10, color="#6e4b2a")
    ax2.set_aspect("equal")
    ax2.set_xlim(-100, 100)
    ax2.set_ylim(-7, 1000 * HEIGHT * 1.3)
    ax2.set_xlabel("x [mm]")
    ax2.set_ylabel("z [mm]")
    ax2.set_title("Shape: rest and at 50 % compression (axisymmetric profile)")
    ax2.legend(loc="upper right", frameon=False, fontsize=9.5, ncol=2)
    ax2.grid(True, alpha=0.3)
    fig.suptitle(f"fiberfluid: mammographic compression of a {mesh.vertex_count}-vertex breast "
                 f"(Y = {YOUNG:g} Pa, γ = {GAMMA:g}, incompressible fluid)", fontsize=12.5)
    fig.tight_layout()
    path = out / "mammography_force.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def main() -> int:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
    out.mkdir(parents=True, exist_ok=True)
    mesh = ff.Mesh.dome(SEGMENTS, RINGS, RADIUS, HEIGHT)
    print(f"dome {SEGMENTS} x {RINGS} ({mesh.vertex_count} vertices): radius {RADIUS} m, height "
          f"{HEIGHT} m, Y {YOUNG} Pa, gamma {GAMMA} N/m, no gravity; nonlinear mode; paddle from "
          f"{HEIGHT * (1 + GAP)} m in {STEPS} steps of {INCREMENTS} increments")
    linear, _ = press(mesh, "linear")
    rows, compressed = press(mesh, "nonlinear")
    print(f"{'step':>4} {'paddle mm':>10} {'compr %':>8} {'force N':>10} {'active':>6} "
          f"{'area cm^2':>10} {'mean p Pa':>10} {'fluid P Pa':>10} {'V/V0 - 1':>11}")
    for k, r in enumerate(rows):
        print(f"{k:4d} {1000 * r.thickness:10.2f} {100 * (1 - r.thickness / HEIGHT):8.1f} "
              f"{r.force:10.5f} {r.active:6d} {1e4 * r.area:10.2f} {r.mean_pressure:10.2f} "
              f"{r.fluid_pressure:10.2f} {r.volume_change:11.1e}")
    print(f"linear mode (the rest shape's matrix): {linear[STEPS // 2].force:.5f} N at 25 %, "
          f"{linear[STEPS].force:.5f} N at 50 %")
    ff.Mesh(compressed, mesh.triangles).save(out / "mammography.obj")
    png = plot(out, mesh, rows, linear, compressed)
    print(f"wrote {png}, {out / 'mammography.obj'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
