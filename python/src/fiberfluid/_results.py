"""Results out of a Body: the per-step History, the point fields, files (.vtp, .vtk, .ply),
PyVista, pictures, the Jupyter summary, and the library's messages in Python terms."""

from __future__ import annotations

import errno as _errno
import html as _html
import math
import os
import re
import sys
import typing as _t
from pathlib import Path

import numpy as np

from ._types import FileError, Status

# ---- the library's messages in Python terms ---------------------------------------------------

# C enum prefixes -> the Body()/add_tool keyword that takes the member's name as a string.
_ENUM_KEYWORDS = {
    "MODE": "mode", "SOLVER": "solver", "VOLUME": "volume", "STEPPING": "stepping", "BC": "bc",
    "MODEL": "model", "FRICTION": "friction", "TOOL": "shape", "GRAB": "falloff",
}
_ENUM_RE = re.compile(r"\bFBF_(MODE|SOLVER|VOLUME|STEPPING|BC|MODEL|FRICTION|TOOL|GRAB)_([A-Z_]+[A-Z])\b")
_DEF_FIELD_RE = re.compile(r"\b(fbf_body_def|fbf_tool_def)\.([a-z_]+)\b")
_BARE_DEF_RE = re.compile(r"(?<![\w.])def\.([a-z_]+)\b")
_AXIS_RE = re.compile(r"\bFBF_AXIS_ALL\b")


def _enum_word(m: "re.Match[str]") -> str:
    kind, name = m.group(1), m.group(2).lower()
    if kind == "GRAB" and name.startswith("falloff_"):
        name = name[len("falloff_"):]
    return f'{_ENUM_KEYWORDS[kind]}="{name}"'


def _def_field(m: "re.Match[str]") -> str:
    call = "Body" if m.group(1) == "fbf_body_def" else "add_tool"
    return f"{call}({m.group(2)}=...)"


# C function and type names -> the Python call or enum (``(fbf_body_fix)`` -> ``(Body.fix)``).
# Every fbf_ name in a message string of src/*.c is here (test_results.py checks the sources); a
# name not in the table still loses its prefix (_C_PREFIXES), so no message says "fbf_".
_FUNCTIONS = {
    "fbf_body_create": "Body()", "fbf_body_create_ex": "Body()",
    "fbf_body_create_from_float": "Body()", "fbf_default_body_def": "Body()",
    "fbf_default_tool_def": "Body.add_tool()", "fbf_body_def": "Body()", "fbf_tool_def": "Body.add_tool()",
    "fbf_body_destroy": "Body.close", "fbf_body_clone": "Body.clone",
    "fbf_body_fix": "Body.fix", "fbf_body_fix_many": "Body.fix",
    "fbf_body_set_acceleration": "Body.set_acceleration",
    "fbf_body_set_displacement": "Body.set_displacement",
    "fbf_body_set_force": "Body.set_force", "fbf_body_set_forces": "Body.set_forces",
    "fbf_body_clear_forces": "Body.clear_forces", "fbf_body_set_volume": "Body.set_volume",
    "fbf_body_set_young": "Body.set_young", "fbf_body_set_density": "Body.set_density",
    "fbf_body_set_surface_tension": "Body.set_surface_tension",
    "fbf_body_reset": "Body.reset", "fbf_body_step": "Body.step", "fbf_body_refactor": "Body.refactor",
    "fbf_body_get_reactions": "Body.reactions",
    "fbf_body_grab": "Body.grab", "fbf_body_grab_ex": "Body.grab",
    "fbf_body_move_grab": "Body.move_grab", "fbf_body_release_grab": "Body.release_grab",
    "fbf_body_get_grab_force": "Body.grab_force", "fbf_body_get_grab_vertices": "Body.grab_vertices",
    "fbf_body_add_tool": "Body.add_tool", "fbf_body_remove_tool": "Tool.remove",
    "fbf_body_set_tool_pose": "Tool.set_pose", "fbf_body_get_tool_pose": "Tool.pose",
    "fbf_body_get_tool_force": "Tool.force", "fbf_body_get_tool_contact": "Tool.contact",
    "fbf_body_haptic_begin": "Body.haptic", "fbf_haptic_force": "Haptic.force",
    "fbf_haptic_sync": "Haptic.sync", "fbf_haptic_end": "Haptic.close",
    "fbf_select_vertices": "Body.select", "fbf_mesh_load_obj": "Mesh.load",
    "fbf_mesh_save_obj": "Mesh.save", "fbf_mesh_check": "Mesh.check",
    "fbf_mesh_repair": "Mesh.repair", "fbf_mesh_quality": "Mesh.quality",
    "fbf_mesh_quality_sized": "Mesh.quality",
    # enum types ("mode 9 is not an fbf_mode" -> "... not a fiberfluid.Mode")
    "fbf_mode": "fiberfluid.Mode", "fbf_model": "fiberfluid.Model", "fbf_solver": "fiberfluid.Solver",
    "fbf_bc": "fiberfluid.BC", "fbf_volume": "fiberfluid.Volume", "fbf_stepping": "fiberfluid.Stepping",
    "fbf_tool_shape": "fiberfluid.ToolShape", "fbf_friction": "fiberfluid.Friction",
    "fbf_grab_falloff": "fiberfluid.GrabFalloff", "fbf_status": "fiberfluid.Status",
}
_C_PREFIXES = (("fbf_body_get_", "Body."), ("fbf_body_", "Body."), ("fbf_haptic_", "Haptic."),
               ("fbf_mesh_", "Mesh."), ("fbf_", ""))
_C_NAME_RE = re.compile(r"\b(an? )?(fbf_[a-z0-9_]*[a-z0-9])\b(\(\))?")

# The float input's C parameters (fbf_body_create_from_float) in terms of Body()'s arrays.
_PHRASES = [(re.compile(a), b) for a, b in (
    (r"\bvertex stride (\d+): must be", r"the positions' row stride (\1 bytes) must be"),
    (r"\btriangle stride (\d+): must be", r"the triangles' row stride (\1 bytes) must be"),
    (r"\bxyz is not aligned for its type", "the positions are not aligned for float32"),
    (r"\btriangles is not aligned for its type", "the triangles are not aligned for uint32"),
    (r"\bxyz is NULL", "the positions are missing"),
    (r"\btriangles is NULL", "the triangles are missing"),
    (r"\bvertex_count >= (\d+)", r"at least \1 vertices"),
    (r"\btriangle_count >= (\d+)", r"at least \1 triangles"),
    (r"\bvertex_count\b", "the vertex count"),
    (r"\btriangle_count\b", "the triangle count"),
    # short call names in the grab messages ("get_grab_force: grab 3 does not exist")
    (r"(?<![\w.])get_grab_(force|vertices)\b", r"grab_\1"),
)]


def _c_name(m: "re.Match[str]") -> str:
    article, name = m.group(1), m.group(2)
    py = _FUNCTIONS.get(name)
    if py is None:
        py = next(p + name[len(c):] for c, p in _C_PREFIXES if name.startswith(c))
    if m.group(3) and not py.endswith("()"):
        py += "()"
    if article:
        py = ("an " if py[0].lower() in "aeiou" else "a ") + py
    return py


def python_terms(message: str) -> str:
    """The library's message with its C identifiers as the Python keywords and calls that set
    them: ``FBF_MODE_NONLINEAR`` -> ``mode="nonlinear"``, ``fbf_body_def.max_increments`` ->
    ``Body(max_increments=...)``, ``fbf_tool_def.radius`` -> ``add_tool(radius=...)``,
    ``FBF_SOLVER_DENSE_LU`` -> ``solver="dense_lu"``, ``def.young_law`` -> ``young_law``, C
    functions as the methods that call them (``fbf_body_fix`` -> ``Body.fix``,
    ``fbf_body_set_tool_pose`` -> ``Tool.set_pose``), C enum types as the package's
    (``fbf_mode`` -> ``fiberfluid.Mode``) and the float input's parameters as Body()'s arrays
    (``vertex stride 14`` -> ``the positions' row stride (14 bytes)``)."""
    if not any(k in message for k in ("FBF_", "fbf_", "def.", "xyz", "stride", "_count", "get_")):
        return message
    out = _ENUM_RE.sub(_enum_word, message)
    out = _DEF_FIELD_RE.sub(_def_field, out)
    out = _BARE_DEF_RE.sub(lambda m: m.group(1), out)
    out = _AXIS_RE.sub('axes="xyz"', out)
    out = _C_NAME_RE.sub(_c_name, out)
    for pattern, words in _PHRASES:
        out = pattern.sub(words, out)
    return out


# ---- the history --------------------------------------------------------------------------------

#: The columns before the tools' (HISTORY_SCHEMA.md, shared with ``fiberfluid run --json``).
BODY_COLUMNS = ("step", "load", "pressure", "volume", "volume_ratio", "max_u")
#: Each tool t's columns, ``tool{t}_`` before each.
TOOL_COLUMNS = ("travel", "fx", "fy", "fz", "force", "area", "active")


def _is_int_column(name: str) -> bool:
    return name == "step" or (name.startswith("tool") and name.endswith("_active"))


def max_displacement(u: np.ndarray) -> float:
    """max over vertices of sqrt((ux*ux + uy*uy) + uz*uz), in that order (the schema's)."""
    if u.shape[0] == 0:
        return 0.0
    return float(np.sqrt((u[:, 0] * u[:, 0] + u[:, 1] * u[:, 1]) + u[:, 2] * u[:, 2]).max())


def _norm3(x: float, y: float, z: float) -> float:
    return math.sqrt((x * x + y * y) + z * z)


class History:
    """The per-step record of a body: one row at the start (step 0) and one after each
    successful :meth:`Body.step` while recording (``with body.record() as h:``), or of a
    :meth:`Body.ramp` (which returns one).

    Columns (the same as ``fiberfluid run --json``'s ``"history"`` and ``--csv``, bit for bit
    for the same press): ``step, load, pressure, volume, volume_ratio, max_u`` then for each
    tool ``t`` present when the recording started, in the order they were added,
    ``tool{t}_travel`` (distance from its position at the start), ``tool{t}_fx, _fy, _fz`` (the
    body's force on it), ``tool{t}_force`` (its length), ``tool{t}_area`` (contact area) and
    ``tool{t}_active`` (vertices it pushes). ``load`` is the ramp's fraction ``step / steps``
    in :meth:`Body.ramp`; in a hand-written loop it is :attr:`load` as set before each step
    (NaN unless set). A removed tool's columns are NaN (``active`` -1) from then on.
    """

    def __init__(self, body: _t.Any) -> None:
        self._body = body
        self._tools = list(body.tools)
        self._start = [t.pose[0] for t in self._tools]
        #: The ``load`` recorded with the next rows (NaN: none).
        self.load: float = math.nan
        self._step = 0
        self._rows: _t.List[_t.List[_t.Any]] = []
        self.columns: _t.List[str] = list(BODY_COLUMNS) + [
            f"tool{t}_{c}" for t in range(len(self._tools)) for c in TOOL_COLUMNS]
        self.recording = False

    # recording
    def __enter__(self) -> "History":
        self.start()
        return self

    def __exit__(self, *exc: _t.Any) -> None:
        self.stop()

    def start(self) -> None:
        """Starts recording (writes row 0 if there is none yet)."""
        if self.recording:
            return
        self.recording = True
        self._body._recorders.append(self)
        if not self._rows:
            self.add_row()

    def stop(self) -> None:
        """Stops recording (the rows stay)."""
        if self.recording:
            self.recording = False
            if self in self._body._recorders:
                self._body._recorders.remove(self)

    def _after_step(self) -> None:
        self._step += 1
        self.add_row()

    def add_row(self) -> None:
        """Appends a row of the body as it is now (the step number of the last one recorded)."""
        b = self._body
        lib, h = b._lib, b._h
        pressure = lib.fbf_body_get_pressure(h)
        volume = lib.fbf_body_get_volume(h)
        row: _t.List[_t.Any] = [self._step, float(self.load), pressure, volume,
                                volume / lib.fbf_body_get_rest_volume(h),
                                max_displacement(b.displacements)]
        for tool, p0 in zip(self._tools, self._start):
            if tool.removed:
                row += [math.nan] * 6 + [-1]
                continue
            p = tool.pose[0]
            c = tool.contact
            fx, fy, fz = (float(v) for v in c.force)
            row += [_norm3(float(p[0] - p0[0]), float(p[1] - p0[1]), float(p[2] - p0[2])),
                    fx, fy, fz, _norm3(fx, fy, fz), float(c.area), int(c.active_vertices)]
        self._rows.append(row)

    # reading
    def __len__(self) -> int:
        return len(self._rows)

    def rows(self) -> _t.List[_t.Dict[str, _t.Any]]:
        """The rows as dicts, the keys in column order (as the CLI's JSON history objects)."""
        return [dict(zip(self.columns, r)) for r in self._rows]

    def arrays(self) -> _t.Dict[str, np.ndarray]:
        """The columns as numpy arrays (int64 for step and the active counts, else float64)."""
        out = {}
        for k, name in enumerate(self.columns):
            dtype = np.int64 if _is_int_column(name) else np.float64
            out[name] = np.array([r[k] for r in self._rows], dtype=dtype)
        return out

    def __getitem__(self, column: str) -> np.ndarray:
        return self.arrays()[column]

    def frame(self) -> _t.Any:
        """A pandas DataFrame of the rows when pandas is importable, else :meth:`arrays`."""
        try:
            import pandas as pd
        except ImportError:
            return self.arrays()
        return pd.DataFrame(self.arrays(), columns=self.columns)

    def to_csv(self, path: _t.Union[str, os.PathLike]) -> Path:
        """Writes the rows as CSV ("%.17g", NaN as empty; the CLI's --csv format)."""
        def cell(v: _t.Any) -> str:
            if isinstance(v, float):
                return "" if not math.isfinite(v) else "%.17g" % v
            return str(v)
        text = ",".join(self.columns) + "\n" + "".join(
            ",".join(cell(v) for v in r) + "\n" for r in self._rows)
        return _write_text(path, text)

    def __repr__(self) -> str:
        return f"<fiberfluid.History {len(self._rows)} rows, {len(self._tools)} tools>"

    def _repr_html_(self) -> str:
        f = self.frame()
        if hasattr(f, "to_html"):
            return f.to_html(max_rows=20)
        return _table([(c, f"{v[-1]:.6g}" if len(v) else "") for c, v in f.items()],
                      f"History: {len(self)} rows (last row)")


# ---- fields and files ---------------------------------------------------------------------------

def fields(body: _t.Any) -> _t.Dict[str, np.ndarray]:
    """The body's point fields: displacement, displacement_magnitude, contact_force,
    reaction, applied_force (N×3 or N) and fixed (the FBF_AXIS_* bits, x=1 y=2 z=4)."""
    u = body.displacements
    return {
        "displacement": u,
        "displacement_magnitude": np.sqrt((u[:, 0] * u[:, 0] + u[:, 1] * u[:, 1]) + u[:, 2] * u[:, 2]),
        "contact_force": body.contact_forces,
        "reaction": body.reactions,
        "applied_force": body.applied_forces,
        "fixed": body.fixed.astype(np.int32),
    }


def field_data(body: _t.Any) -> _t.Dict[str, float]:
    """P, V, V0 and V/V0."""
    v, v0 = body.volume, body.rest_volume
    return {"P": body.pressure, "V": v, "V0": v0, "V/V0": v / v0}


def _io_error(path: _t.Any, e: OSError) -> FileError:
    text = e.strerror or os.strerror(e.errno or _errno.EIO)
    return FileError(Status.IO, f"cannot write {os.fspath(path)}: {text}")


def _prepare(path: _t.Union[str, os.PathLike]) -> Path:
    p = Path(path)
    try:
        if p.parent and not p.parent.exists():
            p.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise _io_error(path, e) from e
    return p


def _write_text(path: _t.Union[str, os.PathLike], text: str) -> Path:
    p = _prepare(path)
    try:
        with open(p, "w", encoding="ascii", newline="\n") as f:
            f.write(text)
    except OSError as e:
        raise _io_error(path, e) from e
    return p


def _numbers(a: np.ndarray) -> str:
    """Round-trip exact text of the numbers (repr of each double; ints as ints)."""
    flat = np.asarray(a).ravel()
    if flat.dtype.kind in "iu":
        return " ".join(str(int(v)) for v in flat)
    return " ".join(repr(float(v)) for v in flat)


def _xml_text(body: _t.Any, kind: str) -> str:
    """The body as VTK XML (ASCII) of ``kind`` "PolyData" or "UnstructuredGrid": points,
    triangles, the point fields and the field data P, V, V0, V/V0."""
    xyz, tri = body.positions, body.triangles
    n, f = xyz.shape[0], tri.shape[0]
    out = ['<?xml version="1.0"?>',
           f'<VTKFile type="{kind}" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
           f"<{kind}>", "<FieldData>"]
    for name, v in field_data(body).items():
        out.append(f'<DataArray type="Float64" Name="{name}" NumberOfTuples="1" format="ascii">'
                   f"{repr(float(v))}</DataArray>")
    out.append("</FieldData>")
    if kind == "PolyData":
        out.append(f'<Piece NumberOfPoints="{n}" NumberOfVerts="0" NumberOfLines="0" '
                   f'NumberOfStrips="0" NumberOfPolys="{f}">')
    else:
        out.append(f'<Piece NumberOfPoints="{n}" NumberOfCells="{f}">')
    out.append("<PointData>")
    for name, a in fields(body).items():
        vtype = "Int32" if a.dtype.kind in "iu" else "Float64"
        comps = a.shape[1] if a.ndim == 2 else 1
        out.append(f'<DataArray type="{vtype}" Name="{name}" NumberOfComponents="{comps}" '
                   f'format="ascii">{_numbers(a)}</DataArray>')
    cells = "Polys" if kind == "PolyData" else "Cells"
    out += ["</PointData>", "<Points>",
            f'<DataArray type="Float64" Name="Points" NumberOfComponents="3" format="ascii">'
            f"{_numbers(xyz)}</DataArray>", "</Points>", f"<{cells}>",
            f'<DataArray type="Int64" Name="connectivity" format="ascii">{_numbers(tri)}</DataArray>',
            f'<DataArray type="Int64" Name="offsets" format="ascii">'
            f"{_numbers(np.arange(1, f + 1, dtype=np.int64) * 3)}</DataArray>"]
    if kind != "PolyData":  # VTK_TRIANGLE
        out.append(f'<DataArray type="UInt8" Name="types" format="ascii">{" ".join(["5"] * f)}</DataArray>')
    out += [f"</{cells}>", "</Piece>", f"</{kind}>", "</VTKFile>", ""]
    return "\n".join(out)


def vtp_text(body: _t.Any) -> str:
    """The body as VTK XML PolyData (ASCII; PyVista and ParaView read it)."""
    return _xml_text(body, "PolyData")


def vtu_text(body: _t.Any) -> str:
    """The body as VTK XML UnstructuredGrid of triangles (ASCII; meshio reads it too)."""
    return _xml_text(body, "UnstructuredGrid")


def vtk_text(body: _t.Any) -> str:
    """The body as legacy VTK (ASCII UNSTRUCTURED_GRID of triangles, version 4.2: meshio reads
    it, as do PyVista and ParaView): points, triangles and the point fields only (P, V, V0 in
    the title line)."""
    xyz, tri = body.positions, body.triangles
    n, f = xyz.shape[0], tri.shape[0]
    fd = field_data(body)
    out = ["# vtk DataFile Version 4.2",
           f"fiberfluid body: P {fd['P']!r} V {fd['V']!r} V0 {fd['V0']!r}", "ASCII",
           "DATASET UNSTRUCTURED_GRID", f"POINTS {n} double", _numbers(xyz),
           f"CELLS {f} {4 * f}",
           "\n".join(f"3 {a} {b} {c}" for a, b, c in tri.tolist()),
           f"CELL_TYPES {f}", "\n".join(["5"] * f),
           f"POINT_DATA {n}"]
    for name, a in fields(body).items():
        if a.ndim == 2:
            out += [f"VECTORS {name} double", _numbers(a)]
        else:
            kind = "int" if a.dtype.kind in "iu" else "double"
            out += [f"SCALARS {name} {kind} 1", "LOOKUP_TABLE default", _numbers(a)]
    return "\n".join(out) + "\n"


def ply_text(body: _t.Any) -> str:
    """The body as ASCII PLY: positions, the displacement as ux uy uz and |u| per vertex."""
    xyz, tri = body.positions, body.triangles
    fl = fields(body)
    u, m = fl["displacement"], fl["displacement_magnitude"]
    head = ["ply", "format ascii 1.0", "comment fiberfluid body", f"element vertex {xyz.shape[0]}",
            "property double x", "property double y", "property double z",
            "property double ux", "property double uy", "property double uz",
            "property double displacement_magnitude",
            f"element face {tri.shape[0]}", "property list uchar int vertex_indices",
            "end_header"]
    verts = (" ".join(repr(float(v)) for v in (*p, *d, mm)) for p, d, mm in zip(xyz, u, m))
    faces = (f"3 {a} {b} {c}" for a, b, c in tri.tolist())
    return "\n".join([*head, *verts, *faces]) + "\n"


def save(body: _t.Any, path: _t.Union[str, os.PathLike]) -> Path:
    """Writes the body by the extension of ``path``: ``.obj`` (the shape), ``.vtp`` (VTK XML
    PolyData with the fields), ``.vtu`` (the same as an UnstructuredGrid), ``.vtk`` (legacy
    VTK, point fields), ``.ply``. Folders are made;
    a failure raises :class:`fiberfluid.FileError` with the system's reason."""
    p = Path(path)
    ext = p.suffix.lower()
    if ext == ".obj":
        _prepare(p)
        body.to_mesh().save(p)
        return p
    writers = {".vtp": vtp_text, ".vtu": vtu_text, ".vtk": vtk_text, ".ply": ply_text}
    if ext not in writers:
        raise ValueError(f"save: {os.fspath(path)!r}: the extension must be .obj, .vtp, .vtu, "
                         ".vtk or .ply")
    return _write_text(p, writers[ext](body))


def to_pyvista(body: _t.Any) -> _t.Any:
    """A ``pyvista.PolyData`` of the current shape with the point fields and the field data."""
    try:
        import pyvista as pv
    except ImportError as e:
        raise ImportError("Body.to_pyvista() needs PyVista: pip install pyvista") from e
    tri = body.triangles.astype(np.int64)
    faces = np.hstack([np.full((tri.shape[0], 1), 3, np.int64), tri]).ravel()
    mesh = pv.PolyData(body.positions, faces)
    for name, a in fields(body).items():
        mesh.point_data[name] = a
    for name, v in field_data(body).items():
        mesh.field_data[name] = np.array([v])
    return mesh


def plot(body: _t.Any, scalars: str = "displacement_magnitude", show: bool = True,
         backend: _t.Optional[str] = None, **kwargs: _t.Any) -> _t.Any:
    """Shows the body coloured by a point field (default |u|): with PyVista when it is
    installed (returns the ``pyvista.Plotter``), else a matplotlib 3-D trisurf (returns the
    ``Figure``). ``backend`` ``"pyvista"`` or ``"matplotlib"`` chooses; ``show=False`` only
    builds it (``off_screen`` for PyVista)."""
    if backend not in (None, "pyvista", "matplotlib"):
        raise ValueError("backend must be None, 'pyvista' or 'matplotlib'")
    if backend != "matplotlib":
        try:
            import pyvista as pv
        except ImportError:
            if backend == "pyvista":
                raise ImportError("Body.plot(backend='pyvista') needs PyVista: pip install pyvista") from None
        else:
            pl = pv.Plotter(off_screen=not show)
            pl.add_mesh(to_pyvista(body), scalars=scalars, **kwargs)
            if show:
                pl.show()
            return pl
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise ImportError("Body.plot() needs PyVista or matplotlib: pip install pyvista "
                          "(or pip install matplotlib)") from e
    xyz, tri = body.positions, body.triangles
    values = fields(body)[scalars]
    if values.ndim == 2:
        values = np.sqrt((values * values).sum(axis=1))
    face = values[tri].mean(axis=1)
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    surf = ax.plot_trisurf(xyz[:, 0], xyz[:, 1], xyz[:, 2], triangles=tri, cmap="viridis",
                           linewidth=0, **kwargs)
    surf.set_array(face)
    fig.colorbar(surf, ax=ax, label=scalars)
    ax.set_box_aspect(np.ptp(xyz, axis=0) + 1e-12)
    if show:
        plt.show()
    return fig


# ---- Jupyter ----------------------------------------------------------------------------------

def _table(rows: _t.Sequence[_t.Tuple[str, _t.Any]], title: str) -> str:
    body = "".join(f"<tr><th style='text-align:left'>{_html.escape(str(k))}</th>"
                   f"<td style='text-align:left'>{_html.escape(str(v))}</td></tr>" for k, v in rows)
    return f"<table><caption style='text-align:left'><b>{_html.escape(title)}</b></caption>{body}</table>"


def body_html(body: _t.Any) -> str:
    if body.closed:
        return _table([], "fiberfluid.Body (closed)")
    fd = field_data(body)
    u = body.displacements
    fixed = int(np.count_nonzero(body.fixed))
    rows = [("vertices", body.vertex_count), ("triangles", body.triangle_count),
            ("fibers", body.fiber_count), ("fixed vertices", fixed),
            ("tools", ", ".join(f"{t.id}: {t.shape.name.lower()}" for t in body.tools) or "none"),
            ("P", f"{fd['P']:.6g}"), ("V", f"{fd['V']:.6g}"), ("V/V0", f"{fd['V/V0']:.12f}"),
            ("max |u|", f"{max_displacement(u):.6g}")]
    settings = getattr(body, "_settings", {})
    rows += [(k, v) for k, v in settings.items()]
    return _table(rows, "fiberfluid.Body")


def tool_html(tool: _t.Any) -> str:
    if tool.removed:
        return _table([], f"fiberfluid.Tool {tool.shape.name.lower()} (removed)")
    p, q = tool.pose
    c = tool.contact
    rows = [("id", tool.id), ("shape", tool.shape.name.lower()),
            ("position", np.array2string(p, precision=6)),
            ("rotation (x, y, z, w)", np.array2string(q, precision=6)),
            ("force on the tool", np.array2string(c.force, precision=6)),
            ("contact area", f"{c.area:.6g}"), ("active vertices", c.active_vertices)]
    return _table(rows, "fiberfluid.Tool")


def mesh_html(mesh: _t.Any) -> str:
    xyz = mesh.positions
    lo, hi = (xyz.min(axis=0), xyz.max(axis=0)) if len(xyz) else (np.zeros(3), np.zeros(3))
    rows = [("vertices", mesh.vertex_count), ("triangles", mesh.triangle_count),
            ("bounds min", np.array2string(lo, precision=6)),
            ("bounds max", np.array2string(hi, precision=6))]
    return _table(rows, "fiberfluid.Mesh")


# ---- progress ---------------------------------------------------------------------------------

class StepProgress:
    """The progress of one step: a tqdm bar when tqdm is installed, else a line on stderr."""

    def __init__(self, increments: int, label: str = "step") -> None:
        self.total = increments
        self.label = label
        self.bar: _t.Any = None
        try:
            from tqdm.auto import tqdm
        except ImportError:
            tqdm = None
        if tqdm is not None:
            self.bar = tqdm(total=increments, desc=label, leave=False,
                            unit="increment" if label == "step" else "step")
        self.done = 0

    def update(self, done: int, total: int) -> None:
        if self.bar is not None:
            if total != self.bar.total:
                self.bar.total = total
            self.bar.update(done - self.done)
        else:
            unit = "increment" if self.label == "step" else "step"
            sys.stderr.write(f"\r{self.label}: {unit} {done}/{total}   ")
            sys.stderr.flush()
        self.done = done

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.done:
            sys.stderr.write("\n")
            sys.stderr.flush()
