"""Issue 23, item 4 through the package: a Body from an engine's float32/uint32 buffers read in
place (fbf_body_create_from_float, strided rows), and Body.normals."""

from __future__ import annotations

import numpy as np
import pytest

import fiberfluid as ff

VERTEX = np.dtype([("pos", np.float32, 3), ("normal", np.float32, 3), ("uv", np.float32, 2)])


@pytest.fixture
def sphere():
    return ff.Mesh.icosphere(2, 1.0)


def engine_buffers(mesh):
    """An interleaved vertex buffer (32-byte vertices) and a padded index buffer (16 bytes)."""
    vb = np.zeros(mesh.vertex_count, VERTEX)
    vb["pos"] = mesh.positions * np.array([1.0, 1.1, 0.9])
    vb["normal"] = np.nan  # never read
    ib = np.full((mesh.triangle_count, 4), 0xDEADBEEF, np.uint32)
    ib[:, :3] = mesh.triangles
    return vb, ib


def test_strided_float_buffers_give_the_rounded_double_body(sphere):
    vb, ib = engine_buffers(sphere)
    xyz, tri = vb["pos"], ib[:, :3]
    assert xyz.strides == (32, 4) and tri.strides == (16, 4)  # read in place, not copied
    fixed = np.nonzero(sphere.positions[:, 2] >= 0.8)[0]
    bodies = [ff.Body((xyz, tri)), ff.Body(ff.Mesh(xyz.astype(np.float64), tri.astype(np.int32)))]
    for b in bodies:
        b.fix(fixed)
        b.set_acceleration((0, 0, -1))
        b.step(2)
    assert bodies[0].state_hash == bodies[1].state_hash
    assert np.array_equal(bodies[0].positions, bodies[1].positions)
    assert np.array_equal(bodies[0].rest_positions, xyz.astype(np.float64))
    assert not np.array_equal(bodies[0].positions, bodies[0].rest_positions)


def test_bad_engine_buffers_raise(sphere):
    vb, ib = engine_buffers(sphere)
    ib[7, 1] = 0x80000000  # above INT_MAX: refused, not wrapped
    with pytest.raises(ff.Error, match="triangle 7") as e:
        ff.Body((vb["pos"], ib[:, :3]))
    assert e.value.status == ff.Status.BAD_MESH
    ib[7, 1] = sphere.triangles[7, 1]
    vb["pos"][5, 2] = np.nan
    with pytest.raises(ff.Error, match="vertex 5") as e:
        ff.Body((vb["pos"], ib[:, :3]))
    assert e.value.status == ff.Status.NOT_FINITE


def test_normals(sphere):
    b = ff.Body(sphere)
    n = b.normals
    assert n.shape == (sphere.vertex_count, 3) and n.dtype == np.float64
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-14)
    radial = sphere.positions / np.linalg.norm(sphere.positions, axis=1)[:, None]
    assert np.max(np.linalg.norm(n - radial, axis=1)) < 0.03  # icosphere(2): 0.0236 (O(h))
    s = b.vertex_areas  # the paper's S_i: the same directions, computed by the step's geometry
    assert np.allclose(n, s / np.linalg.norm(s, axis=1)[:, None], atol=1e-12)
    assert np.array_equal(b.normals_f32(), n.astype(np.float32))


# ---- review item 7: buffers the C function cannot read in place are copied -------------------

def record_buffer(mesh, dtype, field=None):
    vb = np.zeros(mesh.vertex_count, dtype)
    if field is not None:
        vb[field] = mesh.positions
    else:
        for k, c in enumerate("xyz"):
            vb[c] = mesh.positions[:, k]
    return vb


PACKED = np.dtype([("p", "<f4", 3), ("pad", "u1", 2)])               # 14-byte rows
UNALIGNED = np.dtype([("pad", "u1", 2), ("p", "<f4", 3), ("q", "u1", 2)])  # p at offset 2
XYZW = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("w", "<f4")])
BIG = np.dtype([("x", ">f4"), ("y", ">f4"), ("z", ">f4")])


@pytest.mark.parametrize("make", [
    lambda m: record_buffer(m, PACKED, "p")["p"],        # stride 14: not a multiple of 4
    lambda m: record_buffer(m, UNALIGNED, "p")["p"],     # unaligned rows
    lambda m: record_buffer(m, PACKED, "p"),             # the record buffer itself
    lambda m: record_buffer(m, UNALIGNED, "p"),
    lambda m: record_buffer(m, XYZW),                    # fields x, y, z (read in place)
    lambda m: record_buffer(m, BIG),                     # big-endian: copied
    lambda m: np.asfortranarray(m.positions.astype(np.float32)),  # columns, not rows
], ids=["stride14", "unaligned", "record14", "record-unaligned", "record-xyzw", "big-endian", "fortran"])
def test_buffers_the_c_side_refuses_are_copied(sphere, make):
    xyz = make(sphere)
    tri = sphere.triangles.astype(np.uint32)
    want = sphere.positions.astype(np.float32).astype(np.float64)
    with ff.Body((xyz, tri)) as b, ff.Body(ff.Mesh(want, sphere.triangles)) as ref:
        assert np.array_equal(b.rest_positions, want)
        assert b.state_hash == ref.state_hash


def test_structured_buffer_without_coordinates_is_a_type_error(sphere):
    vb = np.zeros(sphere.vertex_count, [("a", "<f4", 2), ("b", "<f4", 3), ("c", "<f4", 3)])
    with pytest.raises(TypeError, match=r"no coordinates .*buffer\['pos'\]"):
        ff.Body((vb, sphere.triangles.astype(np.uint32)))


def c_float_message(xyz, stride, tri, tri_stride, n, f):
    """The message fbf_body_create_from_float itself gives for these arguments."""
    import ctypes

    from fiberfluid import _lib
    lib = _lib.load()
    d = _lib.new_body_def(lib)
    d.vertex_count, d.triangle_count = n, f
    handle = ctypes.c_void_p()
    buf = ctypes.create_string_buffer(_lib.ERROR_SIZE)
    st = lib.fbf_body_create_from_float(ctypes.byref(d), xyz, stride, tri, tri_stride,
                                        ctypes.byref(handle), buf, _lib.ERROR_SIZE)
    assert st == ff.Status.INVALID_ARGUMENT and not handle.value
    return buf.value.decode()


def test_float_input_messages_in_python_terms(sphere):
    vb = record_buffer(sphere, UNALIGNED, "p")
    tri = np.ascontiguousarray(sphere.triangles, np.uint32)
    n, f = sphere.vertex_count, sphere.triangle_count
    base = vb.ctypes.data
    for args, words in [((base + 4, 14, tri.ctypes.data, 12, n, f), "the positions' row stride (14 bytes)"),
                        ((base + 2, 16, tri.ctypes.data, 12, n, f), "the positions are not aligned"),
                        ((base + 4, 16, tri.ctypes.data, 10, n, f), "the triangles' row stride (10 bytes)"),
                        ((base + 4, 16, tri.ctypes.data, 12, 3, 1), "at least 4 vertices")]:
        c = c_float_message(*args)
        py = ff.python_terms(c)
        assert words in py, (c, py)
        for name in ("stride 1", "xyz", "vertex_count", "triangle_count", "fbf_"):
            assert name not in py, (c, py)
    with pytest.raises(ff.InvalidArgumentError) as e:  # through Body(): 3 vertices, 1 triangle
        ff.Body((sphere.positions[:3].astype(np.float32), tri[:1]))
    assert "at least 4 vertices and at least 4 triangles (got 3 and 1)" in str(e.value)
    assert "_count" not in str(e.value)
