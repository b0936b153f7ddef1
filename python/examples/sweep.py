"""A parameter sweep in parallel: the paddle force at 30 % compression against Young's modulus and
surface tension.

The set-up mammography.py had before issue 21 (the breast study's 200-vertex dome on a fixed
chest wall, pressed by a rigid paddle, nonlinear mode, no gravity), with the paddle lowered from
1 % above the apex to 70 % of the height in 12 steps of 2 increments, for a 4 x 4 grid of
Young's modulus Y (the bulk fibers, Eq. 6) and surface tension gamma (the mesh-edge fibers, Eq.
7). Each case is one point of fiberfluid.sweep.run, which runs it in a process pool (or any
executor: a Dask Client, a Ray pool, see python/README.md): a Body is made inside its worker
process (bodies hold C handles and are not sent between processes; the parameters and the results
are), each worker's BLAS on one thread, the results back in the order of the cases.

    python examples/sweep.py [output folder, default out] [--workers N] [--segments 36 --rings 12]

prints the table and writes sweep_force.png (the heat map of the force, and the fluid pressure).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Dict, Tuple

import numpy as np

import fiberfluid as ff
from fiberfluid import sweep

YOUNGS = [400.0, 800.0, 1600.0, 3200.0]  # Pa
GAMMAS = [0.0, 2.0, 5.0, 10.0]  # N/m
RADIUS = HEIGHT = 0.07  # m
COMPRESSION, STEPS, INCREMENTS = 0.30, 12, 2
PADDLE = [1.0, 0.0, 0.0, 0.0]  # a plane turned 180 degrees about x: solid where z >= h


def press(young: float, gamma: float, segments: int = 18, rings: int = 6) -> Dict[str, float]:
    """One case: returns the paddle force, the fluid pressure and the contact at the end."""
    t0 = time.perf_counter()
    mesh = ff.Mesh.dome(segments, rings, RADIUS, HEIGHT)
    with ff.Body(mesh, young=young, surface_tension=gamma, density=1000.0, mode="nonlinear") as b:
        b.fix(mesh.positions[:, 2] == 0.0)
        paddle = b.add_tool("plane", rotation=PADDLE, position=[0, 0, 1.01 * HEIGHT])
        for k in range(1, STEPS + 1):
            paddle.set_pose([0, 0, HEIGHT * (1 - COMPRESSION * k / STEPS)])
            b.step(INCREMENTS)
        c = paddle.contact
        return dict(force=c.force[2], pressure=b.pressure, active=c.active_vertices,
                    area=c.area, seconds=time.perf_counter() - t0, error="")


def sweep_cases(workers: int, segments: int,
                rings: int) -> Dict[Tuple[float, float], Dict[str, float]]:
    cases = sweep.grid(young=YOUNGS, gamma=GAMMAS, segments=[segments], rings=[rings])
    results = sweep.run(press, cases, workers=workers)  # a case that fails is reported, not fatal
    out = {}
    for case, r in zip(cases, results):
        if isinstance(r, sweep.Failure):
            r = dict(force=np.nan, pressure=np.nan, active=0, area=np.nan, seconds=0.0,
                     error=f"{r.status or r.type}: {r.message}")
        out[(case["young"], case["gamma"])] = r
    return out


def plot(out: Path, res: Dict[Tuple[float, float], Dict[str, float]], vertices: int) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
    for ax, key, label, cmap, fmt in (
            (axes[0], "force", "paddle force [N]", "magma", "{:.2f}"),
            (axes[1], "pressure", "fluid pressure P [Pa]", "viridis", "{:.0f}")):
        grid = np.array([[res[(y, g)][key] for g in GAMMAS] for y in YOUNGS])
        im = ax.imshow(grid, origin="lower", cmap=cmap, aspect="auto")
        ax.set_xticks(range(len(GAMMAS)), [f"{g:g}" for g in GAMMAS])
        ax.set_yticks(range(len(YOUNGS)), [f"{y:g}" for y in YOUNGS])
        ax.set_xlabel("surface tension γ [N/m]")
        ax.set_ylabel("Young's modulus Y [Pa]")
        ax.set_title(label)
        lo, hi = np.nanmin(grid), np.nanmax(grid)
        for i in range(len(YOUNGS)):
            for j in range(len(GAMMAS)):
                v = grid[i, j]
                text = "failed" if np.isnan(v) else fmt.format(v)
                bright = not np.isnan(v) and (v - lo) > 0.6 * (hi - lo)
                ax.text(j, i, text, ha="center", va="center", fontsize=11,
                        color="black" if bright else "white")
        fig.colorbar(im, ax=ax, label=label)
    fig.suptitle(f"fiberfluid: breast dome ({vertices} vertices) pressed to {100 * COMPRESSION:.0f} % "
                 f"compression, nonlinear mode: {len(res)} cases in parallel", fontsize=12.5)
    fig.tight_layout()
    path = out / "sweep_force.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="out")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--segments", type=int, default=18, help="dome segments (default 18)")
    ap.add_argument("--rings", type=int, default=6, help="dome rings (default 6: 200 vertices)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    res = sweep_cases(args.workers, args.segments, args.rings)
    wall = time.perf_counter() - t0
    print(f"{'Y Pa':>8} {'gamma N/m':>10} {'force N':>10} {'P Pa':>10} {'active':>7} "
          f"{'area cm^2':>10} {'s':>6}")
    for (y, g), r in res.items():
        print(f"{y:8g} {g:10g} {r['force']:10.4f} {r['pressure']:10.2f} {r['active']:7d} "
              f"{1e4 * r['area']:10.2f} {r['seconds']:6.2f}" + (f"  {r['error']}" if r["error"] else ""))
    cpu = sum(r["seconds"] for r in res.values())
    print(f"{len(res)} cases: {cpu:.1f} s of work in {wall:.1f} s with {args.workers} workers")
    vertices = args.segments * (2 * args.rings - 1) + 2
    print(f"wrote {plot(out, res, vertices)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
