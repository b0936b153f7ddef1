"""Mesh.check and Mesh.repair (fbf_mesh_check, fbf_mesh_repair)."""

from __future__ import annotations

import numpy as np
import pytest

import fiberfluid as ff

SPHERE = ff.Mesh.icosphere(1, 1.0)


def test_check_good_mesh():
    r = SPHERE.check()
    assert isinstance(r, ff.MeshReport) and r.ok and r.status == ff.Status.OK
    assert (r.vertex_count, r.triangle_count, r.components) == (42, 80, 1)
    assert r.boundary_edges == 0 and r.message == "" and r.volume > 0


def test_check_counts_problems():
    open_mesh = ff.Mesh(SPHERE.positions, SPHERE.triangles[:-2])
    r = open_mesh.check()
    assert not r.ok and r.status == ff.Status.BAD_MESH and r.boundary_edges > 0 and r.message
    inward = ff.Mesh(SPHERE.positions, SPHERE.triangles[:, ::-1]).check()
    assert not inward.ok and inward.volume < 0
    with pytest.raises(ff.Error) as e:
        SPHERE.check(merge_tolerance=-1)
    assert e.value.status == ff.Status.INVALID_ARGUMENT


def test_repair_orients_and_merges(meshes):
    tri = SPHERE.triangles.copy()
    tri[::3] = tri[::3, ::-1]  # every third face turned inward
    broken = ff.Mesh(SPHERE.positions, tri)
    assert not broken.check().ok
    fixed = broken.repair()
    assert fixed.check().ok and fixed.vertex_count == 42
    with ff.Body(fixed):
        pass
    # duplicated vertices (as an OBJ exporter writes them) are merged
    pos = np.vstack([SPHERE.positions, SPHERE.positions[:1] + 1e-12])
    tri2 = SPHERE.triangles.copy()
    first = np.flatnonzero((tri2 == 0).any(axis=1))[0]
    tri2[first][tri2[first] == 0] = 42
    dup = ff.Mesh(pos, tri2)
    assert dup.check(1e-9).coincident_vertices == 1
    assert dup.repair(1e-9).check().ok
    assert ff.Mesh.load(meshes / "liver.obj").check().unused_vertices == 42
    assert ff.Mesh.load(meshes / "liver.obj").repair().vertex_count == 139
