"""Mesh.check and Mesh.repair (fbf_mesh_check, fbf_mesh_repair)."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import fiberfluid as ff
from conftest import compile_c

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


# ---- Mesh.quality: slivers, creases and fold-backs (warnings) --------------------------------


def _radius_ratios(mesh):
    """2 r / R of every triangle, from the sides and the cross product (numpy, not the library)."""
    p = mesh.positions[mesh.triangles]  # F x 3 corners x 3
    sides = np.linalg.norm(p[:, [1, 2, 0]] - p, axis=2)
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    inscribed = area / (sides.sum(axis=1) / 2)
    circumscribed = sides.prod(axis=1) / (4 * area)
    return 2 * inscribed / circumscribed, area


def _unit_normal(mesh, t):
    a, b, c = mesh.positions[mesh.triangles[t]]
    n = np.cross(b - a, c - a)
    return n / np.linalg.norm(n)


def test_quality_liver_smooth(meshes):
    """The issue's sliver on a crease: triangle 1957 (sides 0.08, 0.45, 0.37; area 0.0015 against
    a median of 0.016), a neighbour folded back on it (normals' dot -0.88). Warnings: the check
    stays ok and the repair leaves them."""
    mesh = ff.Mesh.load(meshes / "liver-smooth.obj")
    report = mesh.check()
    assert report.ok and report.status == ff.Status.OK
    q = report.quality
    assert isinstance(q, ff.MeshQuality) and q.warnings and q == mesh.quality()
    rho, area = _radius_ratios(mesh)
    assert q.worst_triangle == 1957 == int(np.argmin(rho))
    assert abs(q.worst_radius_ratio - rho[1957]) < 1e-12 and q.worst_radius_ratio < 0.01
    assert q.slivers == int((rho < ff.SLIVER_RADIUS_RATIO).sum()) == 10
    assert abs(q.worst_triangle_area - area[1957]) < 1e-12 and abs(area[1957] - 0.0015) < 5e-5
    assert abs(q.median_area - np.median(area)) < 1e-12 and abs(q.median_area - 0.016) < 5e-4
    assert (q.creases, q.fold_backs, q.measured_triangles) == (27, 3, 4384)
    assert q.worst_edge == (59, 1535) and q.worst_edge_triangles == (94, 1957)
    dot = float(_unit_normal(mesh, 94) @ _unit_normal(mesh, 1957))
    assert abs(dot + 0.88) < 0.005
    assert abs(q.worst_edge_angle - np.degrees(np.arccos(dot))) < 1e-6
    assert "triangle 1957" in q.message and "edge 59-1535" in q.message
    repaired = mesh.repair()
    assert repaired.triangle_count == mesh.triangle_count and repaired.quality() == q


def test_quality_clean_meshes(meshes):
    for mesh in (SPHERE, ff.Mesh.icosphere(3, 2.0), ff.Mesh.load(meshes / "ball.obj")):
        q = mesh.quality()
        assert not q.warnings and (q.slivers, q.creases, q.fold_backs) == (0, 0, 0)
        assert q.message == "" and q.worst_radius_ratio > 0.5 and q.worst_edge_angle < 60
        assert q.measured_edges == 3 * mesh.triangle_count // 2
        assert mesh.check().quality == q


def test_quality_of_a_mesh_with_problems():
    """What is sound is measured; bad triangles and misoriented edges are left out."""
    tri = SPHERE.triangles.copy()
    tri[0] = tri[0, ::-1]
    flipped = ff.Mesh(SPHERE.positions, tri)
    r = flipped.check()
    assert not r.ok and r.quality.measured_edges == 120 - 3 and r.quality.fold_backs == 0
    tri[0] = [0, 1, 99]
    q = ff.Mesh(SPHERE.positions, tri).quality()
    assert q.measured_triangles == 79 and q.worst_triangle >= 1
    empty = ff.Mesh(np.zeros((0, 3)), np.zeros((0, 3), np.intc)).quality()
    assert empty.worst_triangle == -1 and empty.worst_edge == (-1, -1) and not empty.warnings


def test_quality_constants_match_the_header(cc, tmp_path):
    src = tmp_path / "quality.c"
    src.write_text(
        "#include <fiberfluid.h>\n#include <stdio.h>\nint main(void) {\n"
        '    printf("%.17g %.17g %.17g\\n", FBF_SLIVER_RADIUS_RATIO, FBF_CREASE_ANGLE, FBF_FOLD_BACK_ANGLE);\n'
        "    return 0;\n}\n"
    )
    exe = compile_c(cc, src, tmp_path / "quality")
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    assert [float(v) for v in out] == [ff.SLIVER_RADIUS_RATIO, ff.CREASE_ANGLE, ff.FOLD_BACK_ANGLE]
