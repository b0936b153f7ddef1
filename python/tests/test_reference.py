"""The package against the C API: each case of tests/ref_driver.c run through Python must give the
same doubles, bit for bit (same library, same inputs)."""

from __future__ import annotations

import dataclasses
from typing import Dict

import numpy as np
import pytest

import fiberfluid as ff


def state(body: ff.Body, prefix: str = "") -> Dict[str, np.ndarray]:
    s = body.stats
    return {
        prefix + "positions": body.positions.reshape(-1),
        prefix + "reactions": body.reactions.reshape(-1),
        prefix + "contact_forces": body.contact_forces.reshape(-1),
        prefix + "pressure": np.array([body.pressure]),
        prefix + "volume": np.array([body.volume]),
        prefix + "stats": np.array([float(v) for v in dataclasses.astuple(s)]),
        prefix + "state_hash": np.array([body.state_hash], dtype=np.uint64),
    }


def contact(tool: ff.Tool) -> np.ndarray:
    c = tool.contact
    return np.array([*c.force, c.area, c.mean_pressure, c.active_vertices, c.iterations], float)


def assert_identical(py: Dict[str, np.ndarray], c: Dict[str, np.ndarray]) -> None:
    assert sorted(py) == sorted(c)
    for key in c:
        a, b = np.asarray(py[key]), c[key]
        assert a.shape == b.shape, key
        # Bit for bit: equal as doubles, including the sign of zeros.
        same = (a == b) & (np.signbit(a) == np.signbit(b)) if a.dtype.kind == "f" else a == b
        if not np.all(same):
            k = int(np.flatnonzero(~same)[0])
            pytest.fail(f"{key}[{k}]: Python {a[k]!r} != C {b[k]!r}")


def sphere_case(clone: bool = False) -> Dict[str, np.ndarray]:
    mesh = ff.Mesh.icosphere(2, 1.0)
    with ff.Body(mesh, young=3.0, surface_tension=3.0, density=1.0) as body:
        body.fix(mesh.positions[:, 2] >= 0.8, "xyz")
        body.set_acceleration([0, 0, -10])
        body.step(10)
        out = state(body)
        if clone:
            with body.clone() as copy:
                copy.set_acceleration(np.array([0, 0, -12], dtype=np.float32))
                copy.step(5)
                out.update(state(copy, "clone_"))
    return out


def test_sphere(run_case):
    assert_identical(sphere_case(), run_case("sphere"))


def test_clone(run_case):
    assert_identical(sphere_case(clone=True), run_case("clone"))


def test_liver2(run_case, meshes):
    mesh = ff.Mesh.load(meshes / "liver2.obj")
    with ff.Body(mesh, young=30, surface_tension=3, density=1) as body:
        top = np.flatnonzero(mesh.positions[:, 2] > 15.6).astype(np.int64)
        body.fix_many(top, ff.Axis.ALL)
        body.set_acceleration((0, 0, -10))
        body.step(4)
        out = state(body)
        body.set_force(7, [0.5, 0, -1])
        body.set_young([40, 30, 20])
        body.set_density(1.1)
        body.step(2)
        out.update(state(body, "second_"))
    assert_identical(out, run_case("liver2"))


def box_support(d: np.ndarray) -> list:
    return [2.0 if d[0] >= 0 else -2.0, 2.0 if d[1] >= 0 else -2.0, 1.0 if d[2] >= 0 else 0.0]


@pytest.mark.parametrize("shape", ["plate", "hull", "support"])
def test_tools(run_case, shape):
    mesh = ff.Mesh.icosphere(2, 1.0)
    flip = [1.0, 0.0, 0.0, 0.0]
    with ff.Body(mesh, young=3.0, surface_tension=3.0, density=1.0) as body:
        body.fix(np.abs(mesh.positions[:, 2]) < 0.05)
        at = np.array([0, 0, 1.01])
        if shape == "plate":
            tool = body.add_tool("plane", rotation=flip, position=at)
        elif shape == "hull":
            box = [[x, y, z] for z in (0, 1) for y in (-2, 2) for x in (-2, 2)]
            tool = body.add_tool(ff.ToolShape.HULL, points=np.array(box, dtype=np.int64), position=at)
        else:
            tool = body.add_tool("support", support=box_support, center=[0, 0, 0.5], position=at)
        out = {}
        for k in (1, 2):
            at = at - [0, 0, 0.15]
            tool.set_pose(at, flip if shape == "plate" else [0, 0, 0, 1])
            body.step(2)
            out[f"contact{k}"] = contact(tool)
        out.update(state(body))
    c = run_case(shape)
    assert_identical(out, c)
    assert c["contact2"][2] != 0 or shape != "plate"


def test_nonlinear(run_case):
    mesh = ff.Mesh.icosphere(1, 1.0)
    with ff.Body(mesh, young=3.0, surface_tension=1.0, density=1.0, mode="nonlinear",
                 young_law="exponential", young_law_user=5.0, stepping=ff.Stepping.EULER) as body:
        body.fix(mesh.positions[:, 1] >= 0.8)
        body.set_acceleration([0, -10, 0])
        body.set_forces([3, 5, 9], [[0.1, 0, 0], [0, 0.2, 0], [0, 0, -0.3]])
        body.step(5)
        out = state(body)
        body.set_young(4)
        body.set_surface_tension(1.2)
        body.step(4)
        out.update(state(body, "second_"))
    assert_identical(out, run_case("nonlinear"))


def test_grab(run_case):
    mesh = ff.Mesh.icosphere(2, 1.0)
    with ff.Body(mesh, young=3.0, surface_tension=3.0, density=1.0) as body:
        body.fix(mesh.positions[:, 2] >= 0.8)
        body.set_acceleration([0, 0, -10])
        body.step(4)
        g = body.grab([1, 0, 0], 0.5)
        body.move_grab(g, [0.05, 0, 0])
        body.step(1)
        body.move_grab(g, np.array([0.1, 0.02, 0]))
        g2 = body.grab((-1, 0, 0), 0.45, falloff="rigid")
        body.move_grab(g2, [-0.05, 0, 0.01])
        body.step(2)
        out = state(body)
        out["force"] = body.grab_force(g)
        out["force2"] = body.grab_force(g2)
        vertices, weights = body.grab_vertices(g)
        out["weights"] = weights
        out["vertices"] = vertices.astype(float)
        body.release_grab(g)
        body.step(2)
        out.update(state(body, "second_"))
    assert_identical(out, run_case("grab"))


def test_python_young_law_equals_builtin():
    """A Python young law computing the exponential law gives the built-in one's doubles."""
    import math

    mesh = ff.Mesh.icosphere(1, 1.0)

    def run(**law):
        with ff.Body(mesh, mode="nonlinear", **law) as b:
            b.fix(mesh.positions[:, 2] >= 0.8)
            b.set_acceleration([0, 0, -10])
            b.step(3)
            return b.positions, b.pressure

    p1, P1 = run(young_law="exponential", young_law_user=2.0)
    p2, P2 = run(young_law=lambda y0, strain: y0 * math.exp(2.0 * strain))
    assert np.array_equal(p1, p2) and P1 == P2
