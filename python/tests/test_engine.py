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
