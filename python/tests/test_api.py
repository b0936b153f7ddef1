"""The rest of the C API through the package: meshes, errors, fixes, loads, material, read-outs."""

from __future__ import annotations

import numpy as np
import pytest

import fiberfluid as ff


@pytest.fixture
def sphere():
    return ff.Mesh.icosphere(2, 1.0)


def test_generators():
    assert [ff.Mesh.icosphere(s).vertex_count for s in range(4)] == [12, 42, 162, 642]
    assert ff.Mesh.octahedron(2.0).vertex_count == 6
    assert np.allclose(np.linalg.norm(ff.Mesh.octahedron(2.0).positions, axis=1), 2.0)
    assert ff.Mesh.icosahedron().triangle_count == 20
    t = ff.Mesh.torus(1.0, 0.3, 12, 8)
    assert (t.vertex_count, t.triangle_count) == (96, 192)
    d = ff.Mesh.dome(18, 6, 0.07, 0.07)
    assert (d.vertex_count, d.triangle_count) == (200, 396)
    with pytest.raises(ff.Error) as e:
        ff.Mesh.torus(1.0, 2.0)
    assert e.value.status == ff.Status.INVALID_ARGUMENT


def test_load_save_roundtrip(tmp_path, meshes):
    m = ff.Mesh.load(meshes / "liver2.obj")
    assert (m.vertex_count, m.triangle_count) == (1170, 2336)
    m.save(tmp_path / "l.obj")
    m2 = ff.Mesh.load(str(tmp_path / "l.obj"))
    assert m2.triangle_count == m.triangle_count and np.array_equal(m2.triangles, m.triangles)
    assert np.array_equal(m2.positions, m.positions)  # %.17g in the file
    quads = ff.Mesh.load(meshes / "ball.obj")
    assert quads.triangle_count == 480


def test_load_errors(tmp_path):
    with pytest.raises(ff.Error) as e:
        ff.Mesh.load(tmp_path / "missing.obj")
    assert e.value.status == ff.Status.IO and isinstance(e.value, ff.FileError)
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 x\n")
    with pytest.raises(ff.FileError) as e:
        ff.Mesh.load(bad)
    assert "3" in e.value.message  # names the line
    with pytest.raises(ff.FileError):  # a missing folder is made (issue 23); a file is no folder
        ff.Mesh.icosahedron().save(bad / "dir.obj")


def test_open_mesh_refused(sphere):
    open_mesh = ff.Mesh(sphere.positions, sphere.triangles[:-1])
    with pytest.raises(ff.Error) as e:
        ff.Body(open_mesh)
    assert e.value.status == ff.Status.BAD_MESH and isinstance(e.value, ff.BadMeshError)
    assert e.value.message and e.value.message in str(e.value)
    flipped = ff.Mesh(sphere.positions, sphere.triangles[:, ::-1])
    with pytest.raises(ff.BadMeshError):
        ff.Body(flipped)
    out_of_range = sphere.triangles.copy()
    out_of_range[0, 0] = sphere.vertex_count
    with pytest.raises(ff.Error) as e:
        ff.Body(ff.Mesh(sphere.positions, out_of_range))
    assert e.value.status in (ff.Status.INVALID_ARGUMENT, ff.Status.BAD_MESH)


def test_out_of_range_vertex(sphere):
    with ff.Body(sphere) as b:
        for call in (lambda: b.fix(sphere.vertex_count), lambda: b.fix([0, -1]),
                     lambda: b.set_force(10**6, [0, 0, 1]),
                     lambda: b.set_forces([0, 500], [[0, 0, 1]] * 2),
                     lambda: b.is_fixed(-1)):
            with pytest.raises(ff.Error) as e:
                call()
            assert e.value.status == ff.Status.INVALID_ARGUMENT
            assert isinstance(e.value, ff.InvalidArgumentError) and e.value.message
        assert not b.fixed.any()  # a failed batch changed nothing


def test_errors_keep_the_body(sphere):
    with ff.Body(sphere) as b:
        with pytest.raises(ff.SingularError) as e:
            b.step()  # nothing holds it
        assert e.value.status == ff.Status.SINGULAR
        with pytest.raises(ff.NotFiniteError):
            b.set_acceleration([0, np.nan, 0])
        with pytest.raises(ff.InvalidArgumentError):
            b.set_young([1, -1, 1])
        with pytest.raises(ff.InvalidArgumentError):
            b.step(0)
        assert np.array_equal(b.positions, sphere.positions)
        assert b.last_error


def test_def_fields(sphere):
    b = ff.Body(sphere, young=(1, 2, 3), surface_tension=0.5, density=2, mode=ff.Mode.NONLINEAR,
                solver="dense_lu", bc="penalty", volume="paper", stepping="euler", tolerance=0,
                max_increment_displacement=float("inf"), fixed_stiffness=1e8,
                fiber_cutoff=0.0, cull_concave=False, recull_each_step=False, max_increments=100,
                refactor_iterations=0, column_cache_bytes=1 << 20)
    b.close()
    with pytest.raises(TypeError, match="'colour'"):
        ff.Body(sphere, colour="red")
    with pytest.raises(TypeError, match="'positions'"):
        ff.Body(sphere, positions=sphere.positions)
    with pytest.raises(ValueError, match="'linear'"):
        ff.Body(sphere, mode="bilinear")
    with pytest.raises(ValueError):
        ff.Body(sphere, solver=17)
    with pytest.raises(TypeError):
        ff.Body(sphere, young="soft")
    with pytest.raises(ff.InvalidArgumentError):
        ff.Body(sphere, max_increments=0)
    with pytest.raises(ff.InvalidArgumentError) as e:
        ff.Body(sphere, young=-1)
    # the library names the offending field, its value and the rule ("young[0] = -1: must be > 0")
    assert e.value.status == ff.Status.INVALID_ARGUMENT
    msg = e.value.message
    assert "young" in msg and "-1" in msg and "> 0" in msg, msg
    assert msg in str(e.value)
    # a cutoff leaves fibers out
    with ff.Body(sphere, fiber_cutoff=1.0) as b:
        assert 0 < b.fiber_count < 162 * 161 // 2


def test_solvers_agree(sphere):
    results = []
    for solver in ff.Solver:
        if not ff.solver_available(solver):
            continue
        with ff.Body(sphere, solver=solver) as b:
            b.fix(sphere.positions[:, 2] >= 0.8)
            b.set_acceleration([0, 0, -10])
            b.step(3)
            results.append(b.positions)
        assert ff.solver_name(solver) == solver.name.lower()
    assert len(results) >= 3
    for r in results[1:]:
        assert np.allclose(r, results[0], atol=1e-10)


def test_fixes(sphere):
    with ff.Body(sphere) as b:
        top = np.flatnonzero(sphere.positions[:, 2] >= 0.8)
        b.fix(top)
        b.fix(0, "x")
        b.fix([1, 2], ff.Axis.Y | ff.Axis.Z)
        b.fix_many(np.array([3, 4]), 5)
        want = np.zeros(b.vertex_count, np.uint32)
        want[top] = 7
        want[0], want[1:3], want[3:5] = 1, 6, 5
        f = b.fixed
        assert f.dtype == np.uint32 and np.array_equal(f, want)
        assert all(b.is_fixed(int(v)) == f[v] for v in range(b.vertex_count))
        b.free([1, 2], "y")
        assert list(b.fixed[1:3]) == [4, 4]
        b.unfix(0)
        b.fix(3, 0)
        assert b.is_fixed(0) == ff.Axis.NONE and b.is_fixed(3) == ff.Axis.NONE
        with pytest.raises(ValueError):
            b.fix(0, "xw")
        with pytest.raises(ValueError):
            b.fix(0, 8)


def test_loads_reset_refactor(sphere):
    with ff.Body(sphere) as b:
        cap = sphere.positions[:, 2] >= 0.8
        b.fix(cap)
        b.refactor()
        b.set_acceleration([0, 0, -10])
        st = b.step(4)
        assert isinstance(st, ff.StepStats) and st.increments == 4
        assert isinstance(b.timings, ff.Timings) and b.timings.solve >= 0
        assert b.pressure != 0 and abs(b.volume / b.rest_volume - 1) < 1e-10
        # the reactions balance the load
        assert -np.sum(b.reactions[:, 2]) == pytest.approx(10 * b.rest_volume, rel=0.05)
        h = b.state_hash
        b.set_forces(np.arange(5), [0, 0, -0.1])
        b.step(1)
        assert b.state_hash != h
        b.clear_forces()
        v = int(np.flatnonzero(cap)[0])
        b.set_displacement(v, [0.0, 0.0, 0.02])
        b.set_volume(1.02 * b.rest_volume)
        b.set_density(1.1)
        b.set_surface_tension(3.2)
        b.set_young(3.5)
        b.step(8)
        assert b.displacements[v, 2] == pytest.approx(0.02)
        assert b.volume == pytest.approx(1.02 * b.rest_volume, rel=1e-10)
        b.reset()
        assert np.array_equal(b.positions, b.rest_positions)
        assert np.array_equal(b.displacements, np.zeros((b.vertex_count, 3)))
        assert b.is_fixed(v) == ff.Axis.ALL  # fixes are kept


def test_clone_and_to_mesh(sphere, tmp_path):
    with ff.Body(sphere) as b:
        b.fix(sphere.positions[:, 2] >= 0.8)
        b.set_acceleration([0, 0, -10])
        b.step(2)
        c = b.clone()
        assert np.array_equal(c.positions, b.positions) and c.state_hash == b.state_hash
        b.step(1)
        c.step(1)
        assert c.state_hash == b.state_hash
        c.close()
        m = b.to_mesh()
        assert isinstance(m, ff.Mesh)
        assert np.array_equal(m.positions, b.positions) and np.array_equal(m.triangles, sphere.triangles)
        m.save(tmp_path / "deformed.obj")
        b.add_tool("plane", position=[0, 0, -3])
        with pytest.raises(ff.UnsupportedError):
            b.clone()


def test_tools_api(sphere):
    with ff.Body(sphere) as b:
        b.fix(np.abs(sphere.positions[:, 2]) < 0.05)
        with pytest.raises(TypeError, match="'radiuss'"):
            b.add_tool("sphere", radiuss=1)
        with pytest.raises(ValueError):
            b.add_tool("cone")
        with pytest.raises(TypeError):
            b.add_tool("hull")
        with pytest.raises(ff.InvalidArgumentError):
            b.add_tool("box", half_extents=[1, 1, -1])
        with pytest.raises(ff.InvalidArgumentError):
            b.add_tool("plane", rotation=[0, 0, 0, 2])
        tools = [
            b.add_tool("plane", position=[0, 0, -1.01]),
            b.add_tool("box", half_extents=[1, 1, 0.5], position=[0, 0, 1.52]),
            b.add_tool(ff.ToolShape.SPHERE, radius=0.3, position=[1.4, 0, 0]),
            b.add_tool("capsule", radius=0.2, half_length=0.5, position=[-1.3, 0, 0]),
            b.add_tool("cylinder", radius=0.2, half_length=0.5, position=[0, 1.3, 0], friction="stick"),
        ]
        assert [t.id for t in tools] == sorted({t.id for t in tools}) and len(b.tools) == 5
        for t in tools[1:]:
            t.set_pose(t.position * 0.9)
        b.step(2)
        contacts = [t.contact for t in tools]
        assert all(isinstance(c, ff.ToolContact) and c.force.shape == (3,) for c in contacts)
        assert contacts[1].active_vertices > 0 and contacts[1].force[2] > 0
        assert np.allclose(b.contact_forces.sum(axis=0), -sum(c.force for c in contacts), atol=1e-9)
        tools[1].remove()
        tools[1].remove()  # idempotent
        assert tools[1].removed and len(b.tools) == 4
        with pytest.raises(ValueError):
            tools[1].contact
        b.step(1)


def test_tool_on_fixed_vertices_is_reported(sphere):
    """A plate on the fixed cap: the cap's vertices inside it are held by their supports and
    counted in the stats (since 0.6.0); the pole (z = 1) is the deepest."""
    with ff.Body(sphere) as b:
        cap = sphere.positions[:, 2] >= 0.8
        b.fix(cap)
        plate = b.add_tool("plane", position=[0, 0, 1.001], rotation=[1, 0, 0, 0])
        plate.set_pose([0, 0, 0.9])
        st = b.step(1)
        assert st.tool_blocked_vertices == int(np.sum(sphere.positions[:, 2] > 0.9 + 1e-9))
        assert st.tool_blocked_vertices > 0
        assert abs(st.tool_blocked_depth - 0.1) <= 1e-12
        assert plate.contact.active_vertices == 0


def test_status_and_errors_pickle():
    import pickle

    e = ff.Error(ff.Status.DIVERGED, "boom")
    e2 = pickle.loads(pickle.dumps(ff.SingularError(ff.Status.SINGULAR, "rigid")))
    assert isinstance(e2, ff.SingularError) and e2.status == ff.Status.SINGULAR and e2.message == "rigid"
    assert "boom" in str(e) and "DIVERGED" in str(e)
    assert ff.status_string(ff.Status.OK)


def test_bodies_in_threads(sphere):
    """Distinct bodies step in distinct threads (ctypes releases the GIL) to the same doubles."""
    from concurrent.futures import ThreadPoolExecutor

    def run(g):
        with ff.Body(sphere) as b:
            b.fix(sphere.positions[:, 2] >= 0.8)
            b.set_acceleration([0, 0, -g])
            b.step(3)
            return b.positions

    gs = [5.0, 7.0, 9.0, 11.0]
    serial = [run(g) for g in gs]
    with ThreadPoolExecutor(2) as pool:
        threaded = list(pool.map(run, gs))
    assert all(np.array_equal(a, b) for a, b in zip(serial, threaded))


def test_grab(sphere):
    """A grab through the package: its patch and weights, its force against the reactions, the
    release, and the refusals (typed in Python, the library's message otherwise)."""
    with ff.Body(sphere, young=3.0, surface_tension=3.0) as body:
        body.fix(sphere.positions[:, 2] >= 0.8)
        body.step(1)
        g = body.grab([1.0, 0.0, 0.0], 0.5)
        vertices, weights = body.grab_vertices(g)
        r = np.linalg.norm(sphere.positions[vertices] - [1.0, 0.0, 0.0], axis=1)
        assert vertices.dtype == np.int32 and np.all(np.diff(vertices) > 0)
        assert np.allclose(weights, (1 - (r / 0.5) ** 2) ** 2, rtol=0, atol=1e-15)
        inside = np.linalg.norm(sphere.positions - [1.0, 0.0, 0.0], axis=1) < 0.5
        assert set(vertices) == set(np.flatnonzero(inside))
        assert np.all(body.fixed[vertices] == ff.Axis.ALL)
        body.move_grab(g, [0.1, 0.0, 0.0])
        body.step(1)
        assert body.stats.refactorizations == 0
        f = body.grab_force(g)
        assert f.shape == (3,) and f[0] > 0
        assert np.allclose(f, -body.reactions[vertices].sum(axis=0), rtol=0, atol=1e-10 * abs(f).sum())
        moved = body.positions[vertices] - sphere.positions[vertices]
        assert np.allclose(moved, weights[:, None] * [0.1, 0.0, 0.0], rtol=0, atol=1e-13)
        rigid = body.grab((-1, 0, 0), 0.4, falloff=ff.GrabFalloff.RIGID)
        assert np.all(body.grab_vertices(rigid)[1] == 1.0)
        with pytest.raises(ff.InvalidArgumentError) as e:
            body.fix(int(vertices[0]))
        assert "held by grab" in e.value.message
        with pytest.raises(ff.InvalidArgumentError) as e:
            body.grab([5.0, 0.0, 0.0], 0.1)
        assert "no vertex within radius" in e.value.message
        with pytest.raises(ff.InvalidArgumentError):
            body.grab([1.0, 0.0, 0.0], -0.1)
        with pytest.raises(ff.NotFiniteError):
            body.grab([1.0, 0.0, 0.0], float("nan"))
        with pytest.raises(ff.NotFiniteError):
            body.move_grab(g, [np.inf, 0, 0])
        with pytest.raises(ValueError):
            body.grab([1.0, 0.0, 0.0], 0.5, falloff="soft")
        with pytest.raises(TypeError):
            body.move_grab(1.0, [0, 0, 0])
        with pytest.raises(OverflowError):
            body.release_grab(2**32 + g)
        body.release_grab(g)
        with pytest.raises(ff.InvalidArgumentError):
            body.grab_force(g)
        body.release_grab(rigid)
        body.step(2)
        assert body.stats.refactorizations == 0
        assert np.allclose(body.positions, sphere.positions, rtol=0, atol=1e-12)
