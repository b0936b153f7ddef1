"""fiberfluid.Mesh: a closed triangle surface held in numpy arrays."""

from __future__ import annotations

import ctypes
import errno
import os
import stat
from typing import Any, Union

import numpy as np

from . import _lib
from ._convert import dptr, int_array, integer, iptr, real, real_array, structured_xyz
from ._types import MeshQuality, MeshReport, Status, make_error

PathLike = Union[str, "os.PathLike[str]"]


def _check(lib: _lib.Library, status: int, message: str = "") -> None:
    if status != 0:
        if not message:
            message = lib.fbf_status_string(status).decode()
        raise make_error(status, message)


def _take(lib: _lib.Library, m: _lib.MeshStruct) -> "Mesh":
    """Copies a C fbf_mesh into a new Mesh and frees the C one."""
    try:
        n, f = m.vertex_count, m.triangle_count
        pos = np.ctypeslib.as_array(m.positions, shape=(n, 3)).copy() if n else np.zeros((0, 3))
        tri = (
            np.ctypeslib.as_array(m.triangles, shape=(f, 3)).astype(np.intc, copy=True)
            if f
            else np.zeros((0, 3), np.intc)
        )
    finally:
        lib.fbf_mesh_free(ctypes.byref(m))
    return Mesh._from_owned(pos, tri)


def _why_not_writable(path: PathLike) -> str:
    """The system's reason a file cannot be written (the C library reports no errno), found
    without creating or changing anything: an existing path is opened for appending without
    O_CREAT (EISDIR, EACCES...); a new one's folder is looked at (ENOENT, ENOTDIR, EACCES)."""
    p = os.fspath(path)
    try:
        if os.path.lexists(p):
            os.close(os.open(p, os.O_WRONLY | os.O_APPEND))
        else:
            folder = os.path.dirname(os.path.abspath(p))
            if not stat.S_ISDIR(os.stat(folder).st_mode):
                raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR))
            if not os.access(folder, os.W_OK | os.X_OK):
                raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))
    except OSError as e:
        return e.strerror or str(e)
    return "the write failed (disk full?)"


class Mesh:
    """A triangle mesh: ``positions`` (N×3 float64) and ``triangles`` (F×3 int32, 0-based,
    counter-clockwise seen from outside).

    ``Mesh(positions, triangles)`` copies its inputs: positions of any real dtype, triangles of
    any integer dtype (or floats holding whole numbers), any memory order; positions may also be
    a structured (record) vertex buffer, read by its fields ``x, y, z`` or its field of three
    numbers (``pos``, ``position``, ``xyz``... or the only one). The arrays it exposes
    are read-only; make a new Mesh to change them. Whether the mesh is a valid closed surface is
    checked where it matters, by :class:`fiberfluid.Body` (and :meth:`check` where available).

    ``trimesh.Trimesh(mesh.positions, mesh.triangles)`` and
    ``Mesh(tm.vertices, tm.faces)`` convert to and from trimesh; :meth:`to_pyvista` makes a
    ``pyvista.PolyData``.
    """

    __slots__ = ("_positions", "_triangles")

    def __init__(self, positions: Any, triangles: Any) -> None:
        pos = real_array(structured_xyz(positions), "positions", (-1, 3)).copy()
        tri = int_array(triangles, "triangles", (-1, 3)).copy()
        self._init(pos, tri)

    def _init(self, pos: np.ndarray, tri: np.ndarray) -> None:
        pos.setflags(write=False)
        tri.setflags(write=False)
        self._positions = pos
        self._triangles = tri

    @classmethod
    def _from_owned(cls, pos: np.ndarray, tri: np.ndarray) -> "Mesh":
        m = cls.__new__(cls)
        m._init(np.ascontiguousarray(pos, np.float64), np.ascontiguousarray(tri, np.intc))
        return m

    @staticmethod
    def coerce(mesh: Any) -> "Mesh":
        """``mesh`` as a Mesh: a Mesh, a ``(positions, triangles)`` pair, or an object with
        ``vertices`` and ``faces`` (a ``trimesh.Trimesh``)."""
        if isinstance(mesh, Mesh):
            return mesh
        if isinstance(mesh, tuple) and len(mesh) == 2:
            return Mesh(*mesh)
        if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
            return Mesh(mesh.vertices, mesh.faces)
        raise TypeError(
            "expected a fiberfluid.Mesh, a (positions, triangles) pair or a trimesh.Trimesh, "
            f"not {type(mesh).__name__}"
        )

    # ---- properties -------------------------------------------------------------------------
    @property
    def positions(self) -> np.ndarray:
        """Vertex positions, N×3 float64 (read-only)."""
        return self._positions

    @property
    def triangles(self) -> np.ndarray:
        """Triangles, F×3 int32 (C ``int``; read-only), 0-based, counter-clockwise from outside."""
        return self._triangles

    @property
    def vertex_count(self) -> int:
        """N, the number of vertices."""
        return int(self._positions.shape[0])

    @property
    def triangle_count(self) -> int:
        """F, the number of triangles."""
        return int(self._triangles.shape[0])

    def _repr_html_(self) -> str:
        from ._results import mesh_html

        return mesh_html(self)

    def __repr__(self) -> str:
        return f"fiberfluid.Mesh({self.vertex_count} vertices, {self.triangle_count} triangles)"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Mesh):
            return NotImplemented
        return np.array_equal(self._positions, other._positions) and np.array_equal(
            self._triangles, other._triangles
        )

    __hash__ = None  # type: ignore[assignment]

    def copy(self) -> "Mesh":
        """A copy (the arrays are copied too)."""
        return Mesh._from_owned(self._positions.copy(), self._triangles.copy())

    def _struct(self) -> _lib.MeshStruct:
        """An fbf_mesh that borrows this mesh's arrays (never pass it to fbf_mesh_free)."""
        m = _lib.MeshStruct()
        m.vertex_count = self.vertex_count
        m.positions = dptr(self._positions)
        m.triangle_count = self.triangle_count
        m.triangles = iptr(self._triangles)
        return m

    # ---- files ------------------------------------------------------------------------------
    @classmethod
    def load(cls, path: PathLike) -> "Mesh":
        """Reads a Wavefront OBJ file (``fbf_mesh_load_obj``: ``v`` and ``f`` lines, polygons
        fanned into triangles). Raises :class:`fiberfluid.Error` (``Status.IO``) naming the line of
        a parse error."""
        lib = _lib.load()
        m = _lib.MeshStruct()
        buf = ctypes.create_string_buffer(_lib.ERROR_SIZE)
        st = lib.fbf_mesh_load_obj(os.fsencode(path), None, ctypes.byref(m), buf, _lib.ERROR_SIZE)
        if st != 0:
            msg = buf.value.decode(errors="replace") or f"{os.fspath(path)}: " + lib.fbf_status_string(st).decode()
            raise make_error(st, msg)
        return _take(lib, m)

    def save(self, path: PathLike) -> None:
        """Writes the mesh as OBJ (``v`` and 1-based ``f`` lines; ``fbf_mesh_save_obj``).
        Missing folders are made; a failure raises :class:`fiberfluid.FileError` with the
        system's reason ("cannot write out/x.obj: Permission denied")."""
        lib = _lib.load()
        m = self._struct()
        parent = os.path.dirname(os.fspath(path))
        try:
            if parent and not os.path.exists(parent):
                os.makedirs(parent)
        except OSError as e:
            _check(lib, Status.IO, f"cannot write {os.fspath(path)}: {e.strerror}")
        st = lib.fbf_mesh_save_obj(os.fsencode(path), ctypes.byref(m))
        if st == Status.IO:
            _check(lib, st, f"cannot write {os.fspath(path)}: {_why_not_writable(path)}")
        _check(lib, st, "")

    # ---- generators -------------------------------------------------------------------------
    @staticmethod
    def _generate(fn_name: str, *args: Any) -> "Mesh":
        lib = _lib.load()
        m = _lib.MeshStruct()
        st = getattr(lib, fn_name)(*args, None, ctypes.byref(m))
        if st != 0:
            lib.fbf_mesh_free(ctypes.byref(m))
            _check(lib, st, f"{fn_name}{args}: " + lib.fbf_status_string(st).decode())
        return _take(lib, m)

    @classmethod
    def icosphere(cls, subdivisions: int = 2, radius: float = 1.0) -> "Mesh":
        """The icosahedron subdivided ``subdivisions`` times, vertices on the sphere of ``radius``
        about the origin: 0 → 12 vertices, 1 → 42, 2 → 162, 3 → 642, 4 → 2562, 5 → 10242."""
        return cls._generate(
            "fbf_mesh_icosphere", integer(subdivisions, "subdivisions"), real(radius, "radius")
        )

    @classmethod
    def octahedron(cls, radius: float = 1.0) -> "Mesh":
        """The octahedron (6 vertices) on the sphere of ``radius``."""
        return cls._generate("fbf_mesh_octahedron", real(radius, "radius"))

    @classmethod
    def icosahedron(cls, radius: float = 1.0) -> "Mesh":
        """The icosahedron (12 vertices) on the sphere of ``radius``."""
        return cls._generate("fbf_mesh_icosahedron", real(radius, "radius"))

    @classmethod
    def torus(
        cls, major_radius: float = 1.0, minor_radius: float = 0.4, segments: int = 24, rings: int = 12
    ) -> "Mesh":
        """A torus about the z axis (genus 1; 0 < minor_radius < major_radius, segments and
        rings >= 3): segments*rings vertices."""
        return cls._generate(
            "fbf_mesh_torus",
            real(major_radius, "major_radius"),
            real(minor_radius, "minor_radius"),
            integer(segments, "segments"),
            integer(rings, "rings"),
        )

    @classmethod
    def dome(
        cls, segments: int = 18, rings: int = 6, radius: float = 0.07, height: float = 0.07
    ) -> "Mesh":
        """A dome on the flat base z = 0 (a breast on the chest wall): segments*(2 rings - 1) + 2
        vertices (the defaults, 18 and 6, give the paper's breast: 200 vertices, 7 cm). Base
        vertices are those with z == 0."""
        return cls._generate(
            "fbf_mesh_dome",
            integer(segments, "segments"),
            integer(rings, "rings"),
            real(radius, "radius"),
            real(height, "height"),
        )

    # ---- check and repair -------------------------------------------------------------------
    @staticmethod
    def _report(r: _lib.MeshReportStruct, status: int, quality: MeshQuality) -> MeshReport:
        vals = {f[0]: getattr(r, f[0]) for f in _lib.MeshReportStruct._fields_ if f[0] != "message"}
        return MeshReport(status=Status(status), message=r.message.decode(errors="replace"),
                          quality=quality, **vals)

    def check(self, merge_tolerance: float = 0.0) -> MeshReport:
        """Every problem of the mesh, counted (``fbf_mesh_check``): holes, non-manifold and
        misoriented edges, degenerate, repeated and duplicate triangles, bad indices, unused,
        coincident (within ``merge_tolerance``) and non-finite vertices, components, volume.
        Returns a :class:`MeshReport` (``report.ok``: a Body accepts the mesh) whose
        ``quality`` holds the warnings (:meth:`quality`: slivers, creases, fold-backs), which
        do not change ``ok``; raises :class:`fiberfluid.Error` only for a bad
        ``merge_tolerance``."""
        lib = _lib.load()
        r = _lib.MeshReportStruct()
        m = self._struct()
        st = lib.fbf_mesh_check(ctypes.byref(m), real(merge_tolerance, "merge_tolerance"), ctypes.byref(r))
        if st not in (Status.OK, Status.BAD_MESH):
            _check(lib, st, r.message.decode(errors="replace"))
        return self._report(r, st, self.quality())

    def quality(self) -> MeshQuality:
        """Slivers, creases and fold-backs, with the worst triangle and edge
        (``fbf_mesh_quality_sized``): warnings of a mesh a Body accepts but a step may find
        hard (see :class:`MeshQuality` for the definitions). Measures what it can of a mesh
        with problems (the sound triangles)."""
        lib = _lib.load()
        q = _lib.MeshQualityStruct()
        m = self._struct()
        st = lib.fbf_mesh_quality_sized(ctypes.byref(m), ctypes.byref(q), ctypes.sizeof(q))
        _check(lib, st, q.message.decode(errors="replace"))
        vals = {f[0]: getattr(q, f[0]) for f in _lib.MeshQualityStruct._fields_ if f[0] != "message"}
        vals["worst_edge"] = tuple(q.worst_edge)
        vals["worst_edge_triangles"] = tuple(q.worst_edge_triangles)
        return MeshQuality(message=q.message.decode(errors="replace"), **vals)

    def repair(self, merge_tolerance: float = 0.0) -> "Mesh":
        """A repaired copy (``fbf_mesh_repair``): out-of-range triangles dropped, vertices
        within ``merge_tolerance`` merged, repeated and duplicate triangles and unused vertices
        dropped, faces oriented consistently and outward. What cannot be repaired (holes,
        non-manifold edges, NaN, degenerate triangles) remains: ``repaired.check()`` says.
        Slivers and creases (warnings, :meth:`quality`) are left as they are."""
        lib = _lib.load()
        out = _lib.MeshStruct()
        after = _lib.MeshReportStruct()
        m = self._struct()
        st = lib.fbf_mesh_repair(ctypes.byref(m), real(merge_tolerance, "merge_tolerance"), None,
                                 ctypes.byref(out), ctypes.byref(after))
        if st not in (Status.OK, Status.BAD_MESH):
            lib.fbf_mesh_free(ctypes.byref(out))
            _check(lib, st, after.message.decode(errors="replace"))
        return _take(lib, out)

    # ---- other libraries --------------------------------------------------------------------
    def to_pyvista(self) -> Any:
        """A ``pyvista.PolyData`` of the mesh (pyvista must be installed)."""
        import pyvista  # type: ignore[import-not-found]

        faces = np.hstack([np.full((self.triangle_count, 1), 3, np.int64), self._triangles])
        return pyvista.PolyData(np.array(self._positions), faces.reshape(-1))

    def to_trimesh(self) -> Any:
        """A ``trimesh.Trimesh`` of the mesh (trimesh must be installed; not processed)."""
        import trimesh  # type: ignore[import-not-found]

        return trimesh.Trimesh(np.array(self._positions), np.array(self._triangles), process=False)
