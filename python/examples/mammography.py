"""Mammographic compression in the craniocaudal (CC) view: two paddles close on a breast.

The Python version of examples/mammography.c (read its header comment for the physics and the
sources): a half-spheroid breast (base radius a on the chest wall z = 0, fixed; height 0.8 a;
500 and 800 ml; 830 vertices) between two paddles perpendicular to the chest wall, at y = -/+ d/2,
closing from 1.01 a to d = 50 mm in 20 steps. E = 3.25 kPa (Samani et al., Phys. Med. Biol. 52,
2007), the elastic model and the fiber model with Y = E (not calibrated: not a prediction), both
in linear mode, no gravity. Units m, kN, kPa; printed in N, cm^2, kPa beside the clinic's
(Sullivan et al., Radiology 181, 1991: median 122.5 N at 46.5 mm; ~22 % of it on the breast,
~2.3 kPa). Each step is checked as the C example checks it.

    python examples/mammography.py [output folder, default out]

writes mammography_force.png (the force curves and the 500 ml dome's side view) and
mammography.obj (the compressed 500 ml shape of the first model that ran).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional

import numpy as np

import fiberfluid as ff

SEGMENTS, RINGS, ASPECT = 36, 12, 0.8
SEPARATION, STEPS, GAP = 0.050, 20, 0.01
MODULUS = 3.25  # kPa
VOLUMES = (500e-6, 800e-6)  # m^3
CLINIC_FORCE, CLINIC_THICKNESS, CLINIC_SHARE, CLINIC_PRESSURE = 122.5, 46.5, 0.22, 2.3


def rotation(side: int) -> List[float]:
    """A plane turned side * 90 degrees about x: solid where side * y >= its height."""
    return [side * math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)]


@dataclass
class Result:
    model: str
    volume: float
    radius: float
    separation: List[float] = field(default_factory=list)
    force: List[float] = field(default_factory=list)  # N, upper paddle
    lower_force: float = 0.0
    area: float = 0.0
    mean_pressure: float = 0.0
    active: int = 0
    wall_inside: int = 0
    seconds: float = 0.0
    shape: Optional[np.ndarray] = None


def squeeze(mesh: ff.Mesh, model: str, volume: float, a: float) -> Result:
    r = Result(model, volume, a)
    start = (1 + GAP) * a
    t0 = time.process_time()
    with ff.Body(mesh, young=MODULUS, surface_tension=0.0, model=model,
                 elastic_modulus=MODULUS, poisson_ratio=0.5) as body:
        wall = mesh.positions[:, 2] == 0.0
        body.fix(wall)  # the chest wall
        paddles = [body.add_tool("plane", rotation=rotation(s), position=[0, s * start, 0])
                   for s in (1, -1)]
        r.separation.append(2000 * start)
        r.force.append(0.0)
        for k in range(1, STEPS + 1):
            half = start + (0.5 * SEPARATION - start) * k / STEPS
            for s, p in zip((1, -1), paddles):
                p.set_pose([0, s * half, 0], rotation(s))
            body.step(1)
            upper, lower = (p.contact for p in paddles)
            y = np.abs(body.positions[:, 1])
            beyond = (y[~wall] - half).max()
            change = body.volume / body.rest_volume - 1
            force = 1000 * upper.force[1]
            if force < r.force[-1] or beyond > 1e-9 * a or abs(change) > 1e-9:
                raise SystemExit(f"{model}, step {k} is not physical: force {force} N after "
                                 f"{r.force[-1]} N, a free vertex {beyond} m beyond a paddle, "
                                 f"V/V0 - 1 = {change}")
            r.separation.append(2000 * half)
            r.force.append(force)
        r.lower_force = -1000 * lower.force[1]
        r.area, r.mean_pressure, r.active = upper.area, upper.mean_pressure, upper.active_vertices
        r.wall_inside = int((y[wall] > half).sum())
        r.shape = body.positions
    r.seconds = time.process_time() - t0
    return r


def plot(out: Path, results: List[Result], mesh: ff.Mesh) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12.5, 5.0))
    for r in results:
        ax.plot(r.separation, r.force, "o-" if r.model == "elastic" else "s--", ms=3,
                label=f"{r.model}, {1e6 * r.volume:.0f} ml")
    ax.invert_xaxis()
    ax.set_xlabel("paddle separation [mm]")
    ax.set_ylabel("upper paddle force [N]")
    ax.set_title("Paddle force against separation (E = 3.25 kPa)")
    ax.grid(True, alpha=0.3)
    ax.legend(frameon=False)
    first = results[0]
    for xyz, style, label in ((mesh.positions, dict(color="#7f8c8d", s=2), "at rest"),
                              (first.shape, dict(color="#c0392b", s=2), "compressed")):
        ax2.scatter(1000 * xyz[:, 2], 1000 * xyz[:, 1], label=label, **style)
    for s in (1, -1):
        ax2.axhline(s * 500 * SEPARATION, color="#34495e", lw=2)
    ax2.axvline(0, color="#e9b384", lw=4)
    ax2.set_aspect("equal")
    ax2.set_xlabel("z, out of the chest wall [mm]")
    ax2.set_ylabel("y, cranio-caudal [mm]")
    ax2.set_title(f"{first.model}, 500 ml: side view, paddles at ±25 mm")
    ax2.legend(frameon=False, loc="upper right")
    fig.tight_layout()
    path = out / "mammography_force.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def main() -> int:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
    out.mkdir(parents=True, exist_ok=True)
    results, meshes = [], {}
    for model in ("elastic", "fibers"):
        for volume in VOLUMES:
            a = (volume / (2.0 / 3.0 * math.pi * ASPECT)) ** (1.0 / 3.0)
            mesh = meshes.setdefault(volume, ff.Mesh.dome(SEGMENTS, RINGS, a, ASPECT * a))
            try:
                results.append(squeeze(mesh, model, volume, a))
            except ff.UnsupportedError as e:
                print(f"{model} model refused: {e.message}")
                break
    print(f"{'model':8} {'ml':>4} {'compr%':>6} {'paddle N':>8} {'lower N':>8} {'area cm2':>8} "
          f"{'p kPa':>7} {'active':>6} {'wall in':>7} {'time s':>6} {'/122.5N':>7} {'/27N':>6} "
          f"{'/2.3kPa':>7}")
    for r in results:
        f = r.force[-1]
        print(f"{r.model:8} {1e6 * r.volume:4.0f} {100 * (1 - SEPARATION / (2 * r.radius)):6.1f} "
              f"{f:8.2f} {r.lower_force:8.2f} {1e4 * r.area:8.1f} {r.mean_pressure:7.3f} "
              f"{r.active:6d} {r.wall_inside:7d} {r.seconds:6.2f} {f / CLINIC_FORCE:7.2f} "
              f"{f / (CLINIC_SHARE * CLINIC_FORCE):6.2f} {r.mean_pressure / CLINIC_PRESSURE:7.2f}")
    print(f"clinic (Sullivan et al. 1991): median {CLINIC_FORCE} N at {CLINIC_THICKNESS} mm; about "
          f"{100 * CLINIC_SHARE:.0f} % on the breast itself, ~{CLINIC_PRESSURE} kPa mean pressure")
    first = results[0]
    ff.Mesh(first.shape, meshes[first.volume].triangles).save(out / "mammography.obj")
    png = plot(out, results, meshes[VOLUMES[0]])
    print(f"wrote {png}, {out / 'mammography.obj'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
