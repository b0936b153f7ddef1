"""numpy in and out: dtypes converted or refused with a clear TypeError / ValueError."""

from __future__ import annotations

import numpy as np
import pytest

import fiberfluid as ff

SPHERE = ff.Mesh.icosphere(1, 1.0)


def hung(mesh) -> np.ndarray:
    with ff.Body(mesh) as b:
        b.fix(b.rest_positions[:, 2] >= 0.8)
        b.set_acceleration([0, 0, -10])
        b.step(2)
        return b.positions


REFERENCE = hung(SPHERE)


@pytest.mark.parametrize(
    "positions, triangles",
    [
        (SPHERE.positions, SPHERE.triangles.astype(np.int64)),
        (SPHERE.positions, SPHERE.triangles.astype(np.uint16)),
        (SPHERE.positions, SPHERE.triangles.astype(np.float64)),  # whole numbers
        (np.asfortranarray(SPHERE.positions), np.asfortranarray(SPHERE.triangles)),
        (np.repeat(SPHERE.positions, 2, axis=0)[::2], SPHERE.triangles[:, :].T.copy().T),
        (SPHERE.positions.tolist(), SPHERE.triangles.tolist()),
    ],
    ids=["int64", "uint16", "float-whole", "fortran", "strided", "lists"],
)
def test_inputs_converted(positions, triangles):
    m = ff.Mesh(positions, triangles)
    assert m.positions.dtype == np.float64 and m.positions.flags.c_contiguous
    assert m.triangles.dtype == np.int32 and m.triangles.flags.c_contiguous
    assert np.array_equal(hung(m), REFERENCE)


def test_float32_positions():
    p32 = SPHERE.positions.astype(np.float32)
    m = ff.Mesh(p32, SPHERE.triangles.astype(np.int64))
    assert m.positions.dtype == np.float64
    assert np.array_equal(m.positions, p32.astype(np.float64))
    with ff.Body(m) as b:
        assert np.array_equal(b.rest_positions, p32.astype(np.float64))


def test_body_from_pair_and_trimesh_like():
    class TriMeshLike:
        vertices = SPHERE.positions
        faces = SPHERE.triangles.astype(np.int64)

    for m in [(SPHERE.positions, SPHERE.triangles), TriMeshLike()]:
        assert np.array_equal(hung(m), REFERENCE)


def test_mesh_copies_and_is_read_only():
    p = SPHERE.positions.copy()
    m = ff.Mesh(p, SPHERE.triangles)
    p[0] = 99
    assert m.positions[0, 0] != 99
    with pytest.raises(ValueError):
        m.positions[0, 0] = 1.0


@pytest.mark.parametrize(
    "positions, triangles, exc, words",
    [
        (np.array([["a", "b", "c"]] * 4), [[0, 1, 2]], TypeError, "real numbers"),
        (np.zeros((4, 3), bool), [[0, 1, 2]], TypeError, "bool"),
        (np.zeros((4, 3), complex), [[0, 1, 2]], TypeError, "real numbers"),
        (np.zeros((4, 2)), [[0, 1, 2]], ValueError, "shape (N, 3)"),
        (np.zeros(12), [[0, 1, 2]], ValueError, "shape (N, 3)"),
        (np.zeros((4, 3)), [[0, 1, 2, 3]], ValueError, "shape (N, 3)"),
        (np.zeros((4, 3)), [[0, 1.5, 2]], ValueError, "whole numbers"),
        (np.zeros((4, 3)), np.array([["0", "1", "2"]]), TypeError, "integers"),
        (np.zeros((4, 3)), np.array([[0, 1, 2]], dtype=bool), TypeError, "integers"),
        (np.zeros((4, 3)), [[0, 1, 2**40]], ValueError, "C int"),
        (np.zeros((4, 3)), [[0, 1], [2]], ValueError, "triangles"),
        (np.zeros((4, 3)), [[0, 1, None]], TypeError, "objects"),
    ],
)
def test_refused(positions, triangles, exc, words):
    with pytest.raises(exc) as e:
        ff.Mesh(positions, triangles)
    assert words in str(e.value)


def test_outputs_are_new_float64_arrays():
    with ff.Body(SPHERE) as b:
        for name in ("positions", "rest_positions", "displacements", "vertex_areas", "reactions",
                     "contact_forces"):
            a = getattr(b, name)
            assert a.shape == (SPHERE.vertex_count, 3) and a.dtype == np.float64, name
        a1, a2 = b.positions, b.positions
        a1[:] = 0
        assert not np.array_equal(a1, a2)
        assert b.positions_f32().dtype == np.float32
        assert b.triangles.dtype == np.int32 and np.array_equal(b.triangles, SPHERE.triangles)
        assert b.fixed.shape == (SPHERE.vertex_count,)


def test_vector_and_index_arguments():
    with ff.Body(SPHERE) as b:
        with pytest.raises(ValueError, match=r"shape \(3,\)"):
            b.set_acceleration([0, 0])
        with pytest.raises(TypeError):
            b.set_acceleration("down")
        with pytest.raises(TypeError):
            b.fix(True)
        with pytest.raises(ValueError, match="mask"):
            b.fix(np.ones(3, bool))
        with pytest.raises(ValueError, match="shape"):
            b.set_forces([1, 2], [[1, 2, 3]])
        with pytest.raises(TypeError):
            b.step(1.5)
        with pytest.raises(TypeError):
            b.set_volume("big")
        b.fix(np.int64(3))
        b.fix(np.array([4, 5], dtype=np.uint8), "xz")
        assert b.is_fixed(3) == ff.Axis.ALL and b.is_fixed(4) == ff.Axis.X | ff.Axis.Z


def test_trimesh_roundtrip():
    trimesh = pytest.importorskip("trimesh")
    tm = SPHERE.to_trimesh()
    assert isinstance(tm, trimesh.Trimesh) and tm.is_watertight
    assert np.array_equal(hung(tm), REFERENCE)
    back = ff.Mesh(tm.vertices, tm.faces)
    assert back == SPHERE


def test_to_pyvista_arrays(monkeypatch):
    """to_pyvista() with a stand-in pyvista module (the real one pulls in VTK): PolyData gets a
    copy of the points (N x 3 float64) and the faces in VTK's cell layout [3, a, b, c, 3, ...]."""
    import sys
    import types

    calls = []

    class PolyData:
        def __init__(self, points, faces):
            calls.append((points, faces))

    monkeypatch.setitem(sys.modules, "pyvista", types.SimpleNamespace(PolyData=PolyData))
    poly = SPHERE.to_pyvista()
    assert isinstance(poly, PolyData) and len(calls) == 1
    points, faces = calls[0]
    assert isinstance(points, np.ndarray) and points.dtype == np.float64
    assert np.array_equal(points, SPHERE.positions)
    assert not np.shares_memory(points, SPHERE.positions)
    assert points.flags.writeable  # pyvista may write to its points
    nt = SPHERE.triangle_count
    assert isinstance(faces, np.ndarray) and faces.ndim == 1 and faces.shape == (4 * nt,)
    assert np.issubdtype(faces.dtype, np.integer)
    cells = faces.reshape(nt, 4)
    assert (cells[:, 0] == 3).all()
    assert np.array_equal(cells[:, 1:], SPHERE.triangles)
    # the first cell spelled out: [3, a, b, c]
    assert faces[:4].tolist() == [3, *SPHERE.triangles[0].tolist()]


def test_to_pyvista_without_pyvista(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "pyvista", None)  # import pyvista raises ImportError
    with pytest.raises(ImportError):
        SPHERE.to_pyvista()


# Integers that do not fit their C type are refused (ctypes would keep their low bits: a
# force on vertex 2**32 + 5 went to vertex 5, step(2**32 + 3) took 3 increments).
@pytest.mark.parametrize(
    "call",
    [
        lambda b: b.set_force(2**32 + 5, [0, 0, 1]),
        lambda b: b.set_force(-(2**31) - 1, [0, 0, 1]),
        lambda b: b.set_displacement(2**40, [0, 0, 0]),
        lambda b: b.fix(2**32, "xyz"),
        lambda b: b.step(2**32 + 3),
    ],
    ids=["force-vertex", "force-negative", "displacement-vertex", "fix-vertex", "step"],
)
def test_integers_beyond_c_are_refused(call):
    with ff.Body(SPHERE) as b:
        b.fix(b.rest_positions[:, 2] >= 0.8)
        before = b.positions.copy()
        with pytest.raises(OverflowError):
            call(b)
        b.step(1)  # nothing was applied: no load, the body stays at rest
        assert np.array_equal(b.positions, before)


def test_size_beyond_size_t_is_refused():
    with pytest.raises(OverflowError):
        ff.Body(SPHERE, column_cache_bytes=2**64)
    with pytest.raises(ValueError):
        ff.Body(SPHERE, column_cache_bytes=-1)
    with ff.Body(SPHERE, column_cache_bytes=2**64 - 1):
        pass
