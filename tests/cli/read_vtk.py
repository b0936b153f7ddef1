"""Reads every VTK file `fiberfluid run` wrote into the given folders, the way a user would.

.vtu and .vtk: meshio.read (meshio reads no .vtp: it has no PolyData reader, legacy or XML).
.vtp: parsed as VTK XML PolyData here (ElementTree; the counts, the offsets, the indices) and
compared, number for number, with the .vtu of the same frame when there is one (meshio's reading
of it). With the `vtk` package installed (not needed), also VTK's own vtkXMLPolyDataReader; with
PyVista, its PVDReader on each .pvd.
Each .pvd: its DataSets name files that exist, their times rise, one per part per frame.

Usage: python read_vtk.py DIR... ; prints one line per folder, exits 1 on the first mismatch.
"""
import glob
import os
import sys
import xml.etree.ElementTree as ET

import meshio
import numpy as np

BODY_POINT = ["displacement", "displacement_magnitude", "contact_force", "reaction",
              "applied_force", "fixed"]
BODY_FIELD = ["pressure", "volume", "rest_volume", "volume_ratio", "load", "time", "step", "steps"]
TOOL_FIELD = ["tool", "force", "force_magnitude", "area", "active_vertices", "travel", "load",
              "time", "step"]


def numbers(array, dtype):
    return np.array(array.text.split(), dtype=dtype)


def read_vtp(path):
    """The PolyData as (points, triangles, point arrays, field arrays)."""
    root = ET.parse(path).getroot()
    assert root.tag == "VTKFile" and root.get("type") == "PolyData", (path, root.attrib)
    (grid,) = root.findall("PolyData")
    (piece,) = grid.findall("Piece")
    n, nt = int(piece.get("NumberOfPoints")), int(piece.get("NumberOfPolys"))
    points = numbers(piece.find("Points/DataArray"), float).reshape(n, 3)
    polys = {a.get("Name"): numbers(a, np.int64) for a in piece.findall("Polys/DataArray")}
    assert list(polys["offsets"]) == list(range(3, 3 * nt + 1, 3)), path
    triangles = polys["connectivity"].reshape(nt, 3)
    assert triangles.min() >= 0 and triangles.max() < n, path
    point = {}
    for a in piece.findall("PointData/DataArray"):
        c = int(a.get("NumberOfComponents"))
        v = numbers(a, int if a.get("type") == "Int32" else float)
        assert v.size == n * c, (path, a.get("Name"), v.size, n, c)
        point[a.get("Name")] = v.reshape(n, c) if c > 1 else v
    field = {a.get("Name"): numbers(a, float) for a in grid.findall("FieldData/DataArray")}
    assert piece.find("CellData") is None, (path, "cell data")
    return points, triangles, point, field


def check_vtk_module(path, n, nt):
    """VTK's own XML PolyData reader, when VTK is installed (PyVista brings it; CI sets
    FBF_REQUIRE_VTK=1, and then its absence is a failure)."""
    try:
        import vtk  # noqa: F401 (optional)
    except ImportError:
        if os.environ.get("FBF_REQUIRE_VTK") == "1":
            raise
        return
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    out = r.GetOutput()
    assert out.GetNumberOfPoints() == n and out.GetNumberOfPolys() == nt, path
    assert out.GetFieldData().GetNumberOfArrays() > 0, path


def check_meshio(path):
    m = meshio.read(path)
    assert len(m.cells) == 1 and m.cells[0].type == "triangle", (path, m.cells)
    assert not m.cell_data, (path, "cell data", list(m.cell_data))
    tool = "_tool" in os.path.basename(path)
    want = TOOL_FIELD if tool else BODY_FIELD
    assert sorted(m.field_data) == sorted(want), (path, sorted(m.field_data))
    if not tool:
        assert sorted(m.point_data) == sorted(BODY_POINT), (path, list(m.point_data))
        u = m.point_data["displacement"]
        mag = np.sqrt((u[:, 0] * u[:, 0] + u[:, 1] * u[:, 1]) + u[:, 2] * u[:, 2])
        assert np.array_equal(mag, np.ravel(m.point_data["displacement_magnitude"])), path
    return m


def check_pvd(path):
    folder = os.path.dirname(path)
    root = ET.parse(path).getroot()
    sets = root.findall("Collection/DataSet")
    assert sets, path
    parts = sorted({int(d.get("part")) for d in sets})
    assert parts == list(range(len(parts))), (path, parts)
    times = [float(d.get("timestep")) for d in sets]
    assert times == sorted(times), (path, times)
    for d in sets:
        assert os.path.exists(os.path.join(folder, d.get("file"))), (path, d.get("file"))
    assert len(sets) == len(parts) * len(set(times)), path
    check_pyvista(path, sorted(set(times)), len(parts))
    return len(set(times)), len(parts)


def check_pyvista(path, times, parts):
    """With PyVista installed (not needed): its PVDReader gives each frame's body and tools."""
    try:
        import pyvista
    except ImportError:
        if os.environ.get("FBF_REQUIRE_VTK") == "1":
            raise
        return
    reader = pyvista.get_reader(path)
    assert list(reader.time_values) == times, (path, reader.time_values, times)
    for t in times:
        reader.set_active_time_value(t)
        blocks = reader.read()
        assert blocks.n_blocks == parts and blocks[0].n_points > 0, (path, t, blocks)


def check(folder):
    counts = {"vtp": 0, "vtu": 0, "vtk": 0}
    for path in sorted(glob.glob(os.path.join(glob.escape(folder), "*.vt[uk]"))):
        m = check_meshio(path)
        counts[path[-3:]] += 1
        if path.endswith(".vtk") and os.path.exists(path[:-1] + "u"):
            u = meshio.read(path[:-1] + "u")  # the legacy file and the .vtu say the same
            assert np.array_equal(m.points, u.points), path
            for k, v in u.point_data.items():
                assert np.array_equal(np.asarray(m.point_data[k]).reshape(v.shape), v), (path, k)
            for k, v in u.field_data.items():
                assert np.array_equal(np.ravel(m.field_data[k]), np.ravel(v)), (path, k)
    for path in sorted(glob.glob(os.path.join(glob.escape(folder), "*.vtp"))):
        points, triangles, point, field = read_vtp(path)
        counts["vtp"] += 1
        check_vtk_module(path, len(points), len(triangles))
        tool = "_tool" in os.path.basename(path)
        assert sorted(field) == sorted(TOOL_FIELD if tool else BODY_FIELD), (path, sorted(field))
        twin = path[:-1] + "u"
        if os.path.exists(twin):  # the same frame read by meshio: the same numbers
            u = meshio.read(twin)
            assert np.array_equal(points, u.points), path
            assert np.array_equal(triangles, u.cells[0].data), path
            for k, v in u.point_data.items():
                assert np.array_equal(point[k].reshape(v.shape), v), (path, k)
            for k, v in u.field_data.items():
                assert np.array_equal(field[k], np.ravel(v)), (path, k)
    pvds = [check_pvd(p) for p in sorted(glob.glob(os.path.join(glob.escape(folder), "*.pvd")))]
    print("read_vtk: %s: %d .vtp (XML PolyData), %d .vtu and %d .vtk read by meshio %s, "
          ".pvd (frames, parts): %s" % (folder, counts["vtp"], counts["vtu"], counts["vtk"],
                                        meshio.__version__, pvds))
    return counts


if __name__ == "__main__":
    total = sum(sum(check(d).values()) for d in sys.argv[1:])
    assert total > 0, "no VTK file found"
