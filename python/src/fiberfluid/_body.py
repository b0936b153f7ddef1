"""fiberfluid.Body and fiberfluid.Tool: an fbf_body and its rigid tools."""

from __future__ import annotations

import ctypes
import math
import numbers
import signal
import threading
import weakref
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _lib, _results
from ._convert import SIZE_MAX, dptr, integer, iptr, real, real_array, structured_xyz, vec3, vertex_indices
from ._mesh import Mesh, _take
from ._types import (
    BC,
    Axis,
    Error,
    Friction,
    GrabFalloff,
    Mode,
    Model,
    Solver,
    Status,
    StepStats,
    Stepping,
    Timings,
    HapticInfo,
    ToolContact,
    ToolShape,
    Volume,
    make_error,
)

ArrayLike = Any
AxesLike = Union[str, int, Axis]

_AXIS_LETTERS = {"x": 1, "y": 2, "z": 4}


def parse_axes(axes: AxesLike) -> int:
    """``"xyz"``-style letters (any subset, any order; ``""``, ``"none"``: free; ``"all"``) or
    ``FBF_AXIS_*`` bits (0..7, :class:`Axis`) as bits."""
    if isinstance(axes, str):
        s = axes.strip().lower()
        if s == "all":
            return 7
        if s == "none":
            return 0
        bits = 0
        for ch in s:
            if ch not in _AXIS_LETTERS:
                raise ValueError(f"axes: {axes!r} must be letters of 'xyz' (or 'all', 'none')")
            bits |= _AXIS_LETTERS[ch]
        return bits
    if isinstance(axes, (bool, np.bool_)) or not isinstance(axes, numbers.Integral):
        raise TypeError(f"axes must be a string of x, y, z or FBF_AXIS_* bits, not {type(axes).__name__}")
    if not 0 <= int(axes) <= 7:
        raise ValueError(f"axes: {int(axes)} is not a combination of the bits X=1, Y=2, Z=4")
    return int(axes)


class _Callbacks:
    """The ctypes callbacks of a body's def (progress, young law), shared by its clones (the C
    clone copies the function pointers), and the exception a callback raised in this thread."""

    def __init__(self) -> None:
        self.keep: List[Any] = []
        self.local = threading.local()
        self.user_progress: Optional[Callable[[int, int], Any]] = None

    def store(self, exc: BaseException) -> None:
        if getattr(self.local, "exc", None) is None:
            self.local.exc = exc

    def pop(self) -> Optional[BaseException]:
        exc = getattr(self.local, "exc", None)
        self.local.exc = None
        return exc


def _progress_trampoline(cbs: _Callbacks) -> Any:
    """The def's progress callback: cancels the step when Ctrl-C was pressed during it (the
    flag Body.step's SIGINT handler sets), updates Body.step's progress display, and calls the
    user's ``progress``. The flag is read again last: the handler runs between any two lines."""
    local = cbs.local

    def progress(done: int, total: int, user: Any) -> int:
        try:
            flag = getattr(local, "interrupt", None)
            if flag and flag[0]:
                return 1
            shown = getattr(local, "display", None)
            if shown is not None:
                shown.update(done, total)
            fn = cbs.user_progress
            if fn is not None and fn(done, total):
                return 1
            return 1 if flag and flag[0] else 0
        except BaseException as e:  # noqa: B902 - also KeyboardInterrupt: cancel the step
            cbs.store(e)
            return 1

    return _lib.ProgressFn(progress)


def _young_law_trampoline(fn: Callable[[float, float], float], cbs: _Callbacks) -> Any:
    def law(young0: float, strain: float, user: Any) -> float:
        try:
            return float(fn(young0, strain))
        except BaseException as e:  # noqa: B902
            cbs.store(e)
            return math.nan

    return _lib.YoungLawFn(law)


# Body def fields a caller may set by name, and their conversions.
def _bool_int(v: Any, what: str) -> int:
    if isinstance(v, (bool, np.bool_, numbers.Integral)):
        return 1 if v else 0
    raise TypeError(f"{what} must be a bool, not {type(v).__name__}")


def _size(v: Any, what: str) -> int:
    n = integer(v, what, lo=-(2**63), hi=2**64 - 1)
    if n < 0:
        raise ValueError(f"{what} must be >= 0")
    if n > SIZE_MAX:
        raise OverflowError(f"{what} = {n} does not fit a C size_t (0 .. {SIZE_MAX})")
    return n


_DEF_FIELDS: Dict[str, Callable[[Any, str], Any]] = {
    "mode": lambda v, w: int(Mode.coerce(v, w)),
    "solver": lambda v, w: int(Solver.coerce(v, w)),
    "bc": lambda v, w: int(BC.coerce(v, w)),
    "volume": lambda v, w: int(Volume.coerce(v, w)),
    "stepping": lambda v, w: int(Stepping.coerce(v, w)),
    "fixed_stiffness": real,
    "fiber_cutoff": real,
    "cull_concave": _bool_int,
    "recull_each_step": _bool_int,
    "max_increments": integer,
    "tolerance": real,
    "max_increment_displacement": real,
    "refactor_iterations": integer,
    "column_cache_bytes": _size,
    "model": lambda v, w: int(Model.coerce(v, w)),
    "elastic_modulus": real,
    "poisson_ratio": real,
}
# Fields the package sets itself.
_RESERVED = {
    "struct_size", "header_version", "vertex_count", "positions", "triangle_count", "triangles",
    "allocator", "progress_user",
}


def _young3(young: Any) -> np.ndarray:
    if isinstance(young, (numbers.Real, np.floating, np.integer)) and not isinstance(young, (bool, np.bool_)):
        return np.full(3, float(young))
    return vec3(young, "young")


def _up_axis(up: AxesLike) -> int:
    if isinstance(up, str) and up.strip().lower() in _AXIS_LETTERS:
        return "xyz".index(up.strip().lower())
    if isinstance(up, numbers.Integral) and not isinstance(up, bool) and 0 <= int(up) <= 2:
        return int(up)
    raise ValueError(f"up: {up!r} must be 'x', 'y', 'z' (or 0, 1, 2)")


def _error_of(lib: _lib.Library, handle: int, status: int) -> Error:
    msg = lib.fbf_body_get_last_error(handle).decode(errors="replace")
    return make_error(status, msg or lib.fbf_status_string(status).decode())


def _engine_arrays(mesh: Any) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """``mesh`` as an engine's arrays, read in place by ``fbf_body_create_from_float``: a
    ``(positions, triangles)`` pair of a float32 N×3 array (or a structured vertex buffer,
    :func:`structured_xyz`) and a uint32 F×3 array whose rows may be strided (a field of a
    structured vertex buffer, every other row) but whose three values are adjacent, with
    aligned data and a row stride that is a multiple of 4 bytes (what the C function reads).
    Anything else is None: the Mesh path, which converts and copies."""
    if not (isinstance(mesh, tuple) and len(mesh) == 2):
        return None
    xyz, tri = structured_xyz(mesh[0]), mesh[1]
    if not (isinstance(xyz, np.ndarray) and isinstance(tri, np.ndarray)):
        return None
    for a, dtype in ((xyz, np.float32), (tri, np.uint32)):
        if (a.dtype != dtype or a.ndim != 2 or a.shape[1] != 3 or a.strides[1] != 4
                or a.strides[0] < 12 or a.strides[0] % 4 != 0 or not a.flags.aligned
                or a.ctypes.data % 4 != 0 or a.dtype.byteorder not in "=|"):
            return None
    if xyz.shape[0] < 4 or tri.shape[0] < 4:  # the Mesh path says what a body needs
        return None
    return xyz, tri


class Body:
    """A soft body: a closed surface of elastic fibers filled with incompressible fluid.

    ``Body(mesh, young=3.0, surface_tension=3.0, density=1.0, **fields)`` makes an
    ``fbf_body`` at rest. ``mesh`` is a :class:`Mesh`, a ``(positions, triangles)`` pair or a
    ``trimesh.Trimesh``; a pair of a float32 N×3 and a uint32 F×3 array (an engine's vertex and
    index buffers, rows strided or not; or a structured vertex buffer, as :class:`Mesh` reads
    it) is read in place, without a float64 copy (``fbf_body_create_from_float``), when its
    data is aligned and its row stride a multiple of 4 bytes; other arrays (a packed 14-byte
    vertex, an unaligned field, another dtype or byte order) are copied instead. ``young`` is Y (Eq. 6) for all three directions or ``(Yx, Yy, Yz)``.
    Every other ``fbf_body_def`` field may be given by name: ``mode``, ``solver``, ``bc``,
    ``volume``, ``stepping`` (enum members, their names as strings: ``mode="nonlinear"``, or their
    values), ``fixed_stiffness``, ``fiber_cutoff``, ``cull_concave``, ``recull_each_step``,
    ``max_increments``, ``tolerance``, ``max_increment_displacement``, ``refactor_iterations``,
    ``column_cache_bytes``, ``model`` (``"fibers"``, the default, or ``"elastic"``: a linearly
    elastic solid of ``elastic_modulus`` E and ``poisson_ratio`` 0.5, linear mode; ``young`` is
    then not read; the library validates the values), ``young_law`` (``None``, ``"exponential"`` with
    ``young_law_user=alpha``, or a Python callable ``(young0, strain) -> young``) and
    ``progress`` (a callable ``(done, total) -> bool`` called after each increment of a step; a
    true return cancels the step, which rolls back and raises :class:`fiberfluid.CancelledError`)
    and ``interruptible`` (default True: the body has a progress callback, so that Ctrl-C during
    :meth:`step` cancels it; False leaves the library without one, which keeps its lean
    one-increment drag frames).
    An exception raised in a callback cancels the step (progress) or makes it fail with
    ``Status.NOT_FINITE`` (young law) and is raised again from :meth:`step`, its ``__cause__``
    the :class:`fiberfluid.Error` of the step; the body is unchanged.

    Units are the caller's, but consistent (m, kN, kPa and t/m³; or SI with kg/m³). A failed call
    raises :class:`fiberfluid.Error` and leaves the body as it was. The handle is freed by
    :meth:`close`, by leaving a ``with`` block, or by the garbage collector. One body must not be
    used by two threads at once; distinct bodies may (the GIL is released during C calls).
    """

    def __init__(
        self,
        mesh: Any,
        young: Union[float, Sequence[float]] = 3.0,
        surface_tension: float = 3.0,
        density: float = 1.0,
        **fields: Any,
    ) -> None:
        lib = _lib.load()
        self._lib = lib
        self._handle: Optional[int] = None
        self._tools: Dict[int, Tool] = {}
        self._haptics: List["Haptic"] = []
        self._cbs = _Callbacks()
        self._recorders: List[_results.History] = []
        self._applied: Optional[np.ndarray] = None
        engine = _engine_arrays(mesh)  # float32 + uint32 arrays read in place, or None
        d = _lib.new_body_def(lib)
        if engine is None:
            mesh = Mesh.coerce(mesh)  # a copy: any dtype, stride, alignment or byte order
            pos, tri = mesh.positions, mesh.triangles
            d.vertex_count = mesh.vertex_count
            d.positions = dptr(pos)
            d.triangle_count = mesh.triangle_count
            d.triangles = iptr(tri)
        else:
            d.vertex_count, d.triangle_count = engine[0].shape[0], engine[1].shape[0]
        d.young[:] = list(_young3(young))
        d.surface_tension = real(surface_tension, "surface_tension")
        d.density = real(density, "density")
        law = fields.pop("young_law", None)
        law_user = fields.pop("young_law_user", None)
        progress = fields.pop("progress", None)
        interruptible = fields.pop("interruptible", True)
        for name, value in fields.items():
            if name in _RESERVED:
                raise TypeError(f"Body(): {name!r} is set by the package (from the mesh) and cannot be given")
            conv = _DEF_FIELDS.get(name)
            if conv is None:
                raise TypeError(f"Body() got an unexpected keyword argument {name!r}")
            setattr(d, name, conv(value, name))
        if law is not None:
            if isinstance(law, str) and law.lower() == "exponential":
                alpha = ctypes.c_double(real(law_user if law_user is not None else 0.0, "young_law_user"))
                self._cbs.keep.append(alpha)
                d.young_law = ctypes.cast(lib.cdll.fbf_young_exponential, _lib.YoungLawFn)
                d.young_law_user = ctypes.cast(ctypes.pointer(alpha), ctypes.c_void_p)
            elif callable(law):
                if law_user is not None:
                    raise TypeError("young_law_user is for young_law='exponential' (alpha); a "
                                    "Python young_law carries its own state")
                cb = _young_law_trampoline(law, self._cbs)
                self._cbs.keep.append(cb)
                d.young_law = cb
            else:
                raise TypeError("young_law must be None, 'exponential' or a callable (young0, strain) -> young")
        elif law_user is not None:
            raise TypeError("young_law_user without young_law")
        if progress is not None and not callable(progress):
            raise TypeError("progress must be a callable (done, total) -> bool")
        self._cbs.user_progress = progress
        if progress is not None or interruptible:
            cb = _progress_trampoline(self._cbs)
            self._cbs.keep.append(cb)
            d.progress = cb
        handle = ctypes.c_void_p()
        buf = ctypes.create_string_buffer(_lib.ERROR_SIZE)
        if engine is None:
            st = lib.fbf_body_create_ex(ctypes.byref(d), ctypes.byref(handle), buf, _lib.ERROR_SIZE)
        else:
            xyz, tri = engine
            st = lib.fbf_body_create_from_float(ctypes.byref(d), xyz.ctypes.data, xyz.strides[0],
                                                tri.ctypes.data, tri.strides[0],
                                                ctypes.byref(handle), buf, _lib.ERROR_SIZE)
        exc = self._cbs.pop()
        if st != 0:
            err = make_error(st, buf.value.decode(errors="replace") or lib.fbf_status_string(st).decode())
            if exc is not None:
                raise exc from err
            raise err
        self._settings = {"model": Model(d.model).name.lower(), "mode": Mode(d.mode).name.lower(),
                          "solver": Solver(d.solver).name.lower()}
        self._adopt(handle.value)
        if exc is not None:
            raise exc

    def _adopt(self, handle: Optional[int]) -> None:
        self._handle = handle
        self._finalizer = weakref.finalize(self, self._lib.fbf_body_destroy, handle)

    # ---- lifetime ---------------------------------------------------------------------------
    def close(self) -> None:
        """Destroys the C body now (idempotent). Any use afterwards raises ValueError."""
        if self._handle is not None:
            for hp in list(self._haptics):  # before the body they point to
                hp.close()
            self._handle = None
            self._finalizer()
            for t in self._tools.values():
                t._id = None
            self._tools.clear()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has been called."""
        return self._handle is None

    def __enter__(self) -> "Body":
        self._h
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    @property
    def _h(self) -> int:
        h = self._handle
        if h is None:
            raise ValueError("operation on a closed fiberfluid.Body")
        return h

    def _call(self, fn: Any, *args: Any) -> None:
        st = fn(self._h, *args)
        if st != 0:
            raise _error_of(self._lib, self._h, st)

    def __reduce__(self) -> Any:
        raise TypeError("a fiberfluid.Body holds a C handle and cannot be pickled or copied: "
                        "use body.clone() for a copy, or send the parameters to a worker process "
                        "and make the body there")

    def __repr__(self) -> str:
        if self._handle is None:
            return "<fiberfluid.Body (closed)>"
        return (f"<fiberfluid.Body {self.vertex_count} vertices, {self.fiber_count} fibers, "
                f"P={self.pressure:.6g}, V={self.volume:.6g}>")

    # ---- fixes ------------------------------------------------------------------------------
    def fix(self, vertices: ArrayLike, axes: Optional[AxesLike] = None, up: AxesLike = "z",
            rest: bool = False) -> None:
        """Fixes ``axes`` of ``vertices`` (one index, an array of them, a boolean mask of length
        N, or a selection string as :meth:`select` reads it, e.g. ``"top"`` or
        ``"nearest:-0.39,-0.52,15.05:xy"``); ``axes``: letters of ``"xyz"`` or :class:`Axis`
        bits (default all, or a selection's ``:xy`` suffix); ``0`` / ``""`` frees. A newly
        fixed axis holds the vertex where it is now. All entries are checked first.

        A selection is read as :meth:`select` reads it: ``up`` is the axis of ``"top"`` and
        ``"bottom"`` (default ``"z"``; ``"y"`` for a y-up mesh), of the current shape
        (``rest=True``: the rest shape, as the command line). A selection that takes no vertex
        raises :class:`fiberfluid.InvalidArgumentError` (``fiberfluid run --fix`` refuses it
        too), since fixing nothing would only show later as a singular or drifting body."""
        if isinstance(vertices, str):  # a selection; its ":xy" suffix unless axes is given
            idx, suffix = self._select(vertices, up, rest, True)
            if idx.size == 0:
                raise make_error(Status.INVALID_ARGUMENT, f"selection {vertices!r} takes no vertex")
            bits = suffix if axes is None else parse_axes(axes)
            self._call(self._lib.fbf_body_fix_many, int(idx.size), iptr(idx), bits)
            return
        bits = parse_axes("xyz" if axes is None else axes)
        if isinstance(vertices, numbers.Integral) and not isinstance(vertices, (bool, np.bool_)):
            self._call(self._lib.fbf_body_fix, integer(vertices, "vertex"), bits)
            return
        idx = vertex_indices(vertices, self.vertex_count)
        self._call(self._lib.fbf_body_fix_many, int(idx.size), iptr(idx), bits)

    def fix_many(self, vertices: ArrayLike, axes: AxesLike = "xyz") -> None:
        """``fbf_body_fix_many``: as :meth:`fix` with an array (one factorization at the next
        step when the fixed set changes)."""
        idx = vertex_indices(vertices, self.vertex_count)
        self._call(self._lib.fbf_body_fix_many, int(idx.size), iptr(idx), parse_axes(axes))

    def free(self, vertices: ArrayLike, axes: AxesLike = "xyz") -> None:
        """Frees ``axes`` of ``vertices`` (keeping the others fixed); a freed axis drops its
        prescribed displacement."""
        bits = parse_axes(axes)
        idx = vertex_indices(vertices, self.vertex_count)
        if bits == 7:
            self._call(self._lib.fbf_body_fix_many, int(idx.size), iptr(idx), 0)
            return
        self._check_vertices(idx)
        keep = self.fixed[idx] & ~np.uint32(bits)
        for k in np.unique(keep):
            sel = np.ascontiguousarray(idx[keep == k])
            self._call(self._lib.fbf_body_fix_many, int(sel.size), iptr(sel), int(k))

    unfix = free

    def _check_vertices(self, idx: np.ndarray) -> None:
        n = self.vertex_count
        bad = idx[(idx < 0) | (idx >= n)]
        if bad.size:
            raise make_error(Status.INVALID_ARGUMENT, f"vertex {int(bad[0])} is out of range (0..{n - 1})")

    def is_fixed(self, vertex: int) -> Axis:
        """The :class:`Axis` bits :meth:`fix` fixed on ``vertex`` (``Axis.NONE``: free)."""
        v = integer(vertex, "vertex")
        if not 0 <= v < self.vertex_count:
            raise make_error(Status.INVALID_ARGUMENT, f"vertex {v} is out of range (0..{self.vertex_count - 1})")
        return Axis(self._lib.fbf_body_get_fixed_axes(self._h, v))

    @property
    def fixed(self) -> np.ndarray:
        """N uint32: the FBF_AXIS_* bits each vertex has fixed (0: free)."""
        out = np.zeros(self.vertex_count, np.uint32)
        self._call(self._lib.fbf_body_get_fixed, out.ctypes.data_as(ctypes.POINTER(ctypes.c_uint)))
        return out

    # ---- loads ------------------------------------------------------------------------------
    def set_acceleration(self, a: ArrayLike) -> None:
        """Target acceleration of the fluid (gravity), reached over the next step."""
        a = vec3(a, "acceleration")
        self._call(self._lib.fbf_body_set_acceleration, dptr(a))

    def set_force(self, vertex: int, f: ArrayLike) -> None:
        """Target force on one vertex, reached over the next step."""
        f = vec3(f, "force")
        v = integer(vertex, "vertex")
        self._call(self._lib.fbf_body_set_force, v, dptr(f))
        self._applied_array()[v] = f

    def set_forces(self, vertices: ArrayLike, forces: ArrayLike) -> None:
        """Target forces on many vertices (``forces``: K×3, or one 3-vector for all), in order
        (a vertex listed twice takes its last force); all checked first."""
        idx = vertex_indices(vertices, self.vertex_count)
        f = np.asarray(forces)
        if f.ndim == 1 and f.shape == (3,):
            f = np.broadcast_to(f, (idx.size, 3))
        f = real_array(f, "forces", (idx.size, 3))
        self._call(self._lib.fbf_body_set_forces, int(idx.size), iptr(idx), dptr(f))
        self._applied_array()[idx] = f

    def clear_forces(self) -> None:
        """Every vertex's target force to 0 (released over the next step)."""
        self._call(self._lib.fbf_body_clear_forces)
        self._applied = None

    def _applied_array(self) -> np.ndarray:
        if self._applied is None:
            self._applied = np.zeros((self.vertex_count, 3), np.float64)
        return self._applied

    @property
    def applied_forces(self) -> np.ndarray:
        """N×3: the target force of each vertex last set (:meth:`set_force`, :meth:`set_forces`;
        reached by the next step), as this Body object recorded them."""
        return self._applied_array().copy()

    def set_displacement(self, vertex: int, d: ArrayLike) -> None:
        """Target displacement (from the rest position) of a vertex's fixed axes: a moving
        support, reached over the next step. Components on free axes must be 0."""
        d = vec3(d, "displacement")
        self._call(self._lib.fbf_body_set_displacement, integer(vertex, "vertex"), dptr(d))

    def set_volume(self, volume: float) -> None:
        """Target enclosed volume (> 0), reached over the next step."""
        self._call(self._lib.fbf_body_set_volume, real(volume, "volume"))

    # ---- grabs (fbf_body_grab: a patch held and moved) --------------------------------------
    def grab(self, point: ArrayLike, radius: float,
             falloff: Union[str, int, GrabFalloff] = "smooth") -> int:
        """Holds every vertex within ``radius`` of ``point`` (those not already fixed or held by
        another grab) on all three axes, each with its weight (``falloff``: ``"smooth"``
        ``(1 - (r/radius)^2)^2`` or ``"rigid"`` 1, :class:`GrabFalloff`), and returns the grab's
        id, valid until :meth:`release_grab`. No vertex within the radius: ``InvalidArgumentError``."""
        p = vec3(point, "point")
        fo = GrabFalloff.coerce(falloff, "falloff")
        out = ctypes.c_int(-1)
        self._call(self._lib.fbf_body_grab_ex, dptr(p), real(radius, "radius"), int(fo),
                   ctypes.byref(out))
        return out.value

    def move_grab(self, grab: int, displacement: ArrayLike) -> None:
        """The grab's target displacement (from where the patch was at the grab): each held
        vertex is prescribed its position then plus its weight times it, reached over the next
        step."""
        d = vec3(displacement, "displacement")
        self._call(self._lib.fbf_body_move_grab, integer(grab, "grab"), dptr(d))

    def release_grab(self, grab: int) -> None:
        """Frees the grab's vertices; its force is released over the next step (the body springs
        back)."""
        self._call(self._lib.fbf_body_release_grab, integer(grab, "grab"))

    def grab_force(self, grab: int) -> np.ndarray:
        """The force (3,) the grab exerts on the body: minus the sum of its vertices' reactions,
        along the drag."""
        out = np.zeros(3, np.float64)
        self._call(self._lib.fbf_body_get_grab_force, integer(grab, "grab"), dptr(out))
        return out

    def grab_vertices(self, grab: int) -> Tuple[np.ndarray, np.ndarray]:
        """The grab's vertices (int32, ascending) and their weights (float64)."""
        g = integer(grab, "grab")
        count = ctypes.c_int(0)
        self._call(self._lib.fbf_body_get_grab_vertices, g, 0, None, None, ctypes.byref(count))
        v = np.zeros(count.value, np.int32)
        w = np.zeros(count.value, np.float64)
        self._call(self._lib.fbf_body_get_grab_vertices, g, count.value, iptr(v), dptr(w),
                   ctypes.byref(count))
        return v, w

    # ---- material ---------------------------------------------------------------------------
    def set_young(self, young: Union[float, Sequence[float]]) -> None:
        """Y (one number) or (Yx, Yy, Yz) of the bulk fibers, from the next step on."""
        y = _young3(young)
        self._call(self._lib.fbf_body_set_young, dptr(y))

    def set_surface_tension(self, gamma: float) -> None:
        """gamma of the surface fibers (>= 0), from the next step on."""
        self._call(self._lib.fbf_body_set_surface_tension, real(gamma, "surface_tension"))

    def set_density(self, density: float) -> None:
        """rho of the fluid (>= 0), reached over the next step like a load."""
        self._call(self._lib.fbf_body_set_density, real(density, "density"))

    # ---- stepping ---------------------------------------------------------------------------
    def step(self, increments: int = 1, progress: bool = False) -> StepStats:
        """Moves the loads to their targets in ``increments`` increments (``fbf_body_step``) and
        returns :attr:`stats`. A failed or cancelled step leaves the body as it was and raises
        :class:`fiberfluid.Error`; an exception from a callback (progress, young law, a support
        function) is raised again here.

        ``progress=True`` shows the increments: a tqdm bar when tqdm is installed, else a line
        on stderr. Ctrl-C during the step (in the main thread, with Python's default SIGINT
        handler, and an ``interruptible`` body) cancels it at the next increment: the body rolls
        back and ``KeyboardInterrupt`` is raised (its ``__cause__`` the
        :class:`fiberfluid.CancelledError`). A Ctrl-C after the last increment's check lets the
        step finish (it is kept) and raises ``KeyboardInterrupt`` after it. While a
        :meth:`record` is open, each successful step adds a row to it."""
        n = integer(increments, "increments")
        h = self._h
        local = self._cbs.local
        flag = [False]
        display = _results.StepProgress(n) if progress else None
        old_handler = None
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
            def on_sigint(signum: int, frame: Any) -> None:
                flag[0] = True
            old_handler = signal.signal(signal.SIGINT, on_sigint)
        saved = getattr(local, "interrupt", None), getattr(local, "display", None)
        local.interrupt, local.display = flag, display
        try:
            st = self._lib.fbf_body_step(h, n)
        finally:
            local.interrupt, local.display = saved
            if old_handler is not None:
                signal.signal(signal.SIGINT, old_handler)
            if display is not None:
                display.close()
        exc = self._cbs.pop()
        for t in list(self._tools.values()):
            e = t._pop_exception()
            if exc is None:
                exc = e
        err = _error_of(self._lib, h, st) if st != 0 else None
        if flag[0] and exc is None:
            exc = KeyboardInterrupt()
        if err is None:
            for r in list(self._recorders):
                r._after_step()
        if exc is not None:
            if err is not None:
                raise exc from err
            raise exc
        if err is not None:
            raise err
        return self.stats

    def refactor(self) -> None:
        """Factors the matrix now (``fbf_body_refactor``); the state does not change."""
        self._call(self._lib.fbf_body_refactor)

    def reset(self) -> None:
        """Back to the rest shape with no load applied and no targets (fixes are kept)."""
        self._call(self._lib.fbf_body_reset)
        self._applied = None

    def clone(self) -> "Body":
        """A second body of the same model in the same state (``fbf_body_clone``); refused
        (``UnsupportedError``) for a body with tools."""
        h = self._h
        out = ctypes.c_void_p()
        st = self._lib.fbf_body_clone(h, ctypes.byref(out))
        if st != 0:
            raise _error_of(self._lib, h, st)
        b = Body.__new__(Body)
        b._lib = self._lib
        b._tools = {}
        b._haptics = []
        b._cbs = self._cbs  # the C clone calls the same callbacks
        b._recorders = []
        b._applied = None if self._applied is None else self._applied.copy()
        b._settings = dict(self._settings)
        b._adopt(out.value)
        return b

    # ---- read-outs --------------------------------------------------------------------------
    def _vec_n3(self, fn: Any) -> np.ndarray:
        out = np.empty((self.vertex_count, 3), np.float64)
        self._call(fn, dptr(out))
        return out

    @property
    def vertex_count(self) -> int:
        """N."""
        return int(self._lib.fbf_body_get_vertex_count(self._h))

    @property
    def triangle_count(self) -> int:
        """F."""
        return int(self._lib.fbf_body_get_triangle_count(self._h))

    @property
    def fiber_count(self) -> int:
        """Bulk fibers kept (unordered pairs): N(N-1)/2 without culling or cutoff."""
        return int(self._lib.fbf_body_get_fiber_count(self._h))

    @property
    def state_hash(self) -> int:
        """64-bit FNV-1a hash of the positions, pressure and applied loads."""
        return int(self._lib.fbf_body_get_state_hash(self._h))

    @property
    def positions(self) -> np.ndarray:
        """Current positions, N×3 float64 (a new array)."""
        return self._vec_n3(self._lib.fbf_body_get_positions)

    def positions_f32(self) -> np.ndarray:
        """Current positions, N×3 float32 (``fbf_body_get_positions_f``, for rendering)."""
        out = np.empty((self.vertex_count, 3), np.float32)
        self._call(self._lib.fbf_body_get_positions_f, out.ctypes.data_as(ctypes.POINTER(ctypes.c_float)))
        return out

    @property
    def rest_positions(self) -> np.ndarray:
        """Rest positions, N×3 float64."""
        return self._vec_n3(self._lib.fbf_body_get_rest_positions)

    @property
    def displacements(self) -> np.ndarray:
        """positions - rest_positions, N×3 float64."""
        return self._vec_n3(self._lib.fbf_body_get_displacements)

    @property
    def vertex_areas(self) -> np.ndarray:
        """S_i of the current shape (Eq. 1-2), N×3 float64."""
        return self._vec_n3(self._lib.fbf_body_get_vertex_areas)

    @property
    def normals(self) -> np.ndarray:
        """Area-weighted unit vertex normals of the current shape, N×3 float64
        (``fbf_body_get_normals``; outward, a new array each call)."""
        return self._vec_n3(self._lib.fbf_body_get_normals)

    def normals_f32(self) -> np.ndarray:
        """:attr:`normals` as N×3 float32 (``fbf_body_get_normals_f``, for a vertex buffer)."""
        out = np.empty((self.vertex_count, 3), np.float32)
        self._call(self._lib.fbf_body_get_normals_f, out.ctypes.data_as(ctypes.POINTER(ctypes.c_float)))
        return out

    @property
    def reactions(self) -> np.ndarray:
        """The force each fixed axis exerts on its support (0 on free axes), N×3."""
        return self._vec_n3(self._lib.fbf_body_get_reactions)

    @property
    def contact_forces(self) -> np.ndarray:
        """The tools' force on each vertex, N×3."""
        return self._vec_n3(self._lib.fbf_body_get_contact_forces)

    @property
    def triangles(self) -> np.ndarray:
        """The triangles given at create, F×3 int32."""
        out = np.empty((self.triangle_count, 3), np.intc)
        self._call(self._lib.fbf_body_get_triangles, iptr(out))
        return out

    @property
    def pressure(self) -> float:
        """The accumulated fluid pressure P."""
        return float(self._lib.fbf_body_get_pressure(self._h))

    @property
    def volume(self) -> float:
        """The enclosed volume now."""
        return float(self._lib.fbf_body_get_volume(self._h))

    @property
    def rest_volume(self) -> float:
        """The enclosed volume of the rest shape."""
        return float(self._lib.fbf_body_get_rest_volume(self._h))

    @property
    def last_error(self) -> str:
        """``fbf_body_get_last_error``: the message of the last failed call ("" after a success)."""
        return self._lib.fbf_body_get_last_error(self._h).decode(errors="replace")

    @property
    def stats(self) -> StepStats:
        """What the last step did (:class:`StepStats`)."""
        s = _lib.StepStatsStruct()
        self._call(self._lib.fbf_body_get_stats_sized, ctypes.byref(s), ctypes.sizeof(s))
        return StepStats(**{f[0]: getattr(s, f[0]) for f in _lib.StepStatsStruct._fields_})

    @property
    def timings(self) -> Timings:
        """Wall-clock seconds of the last step (:class:`Timings`)."""
        t = _lib.Timings()
        self._call(self._lib.fbf_body_get_timings_sized, ctypes.byref(t), ctypes.sizeof(t))
        return Timings(t.assembly, t.factor, t.solve)

    # ---- selections, results, files ---------------------------------------------------------
    def _select(self, spec: str, up: AxesLike, rest: bool, allow_axes: bool) -> Tuple[np.ndarray, int]:
        if not isinstance(spec, str):
            raise TypeError(f"a selection must be a string such as 'top' or 'z>15.6', not {type(spec).__name__}")
        if "\0" in spec:  # C would read only up to it
            raise make_error(Status.INVALID_ARGUMENT, f"selection {spec!r}: a NUL character")
        up_axis = _up_axis(up)
        xyz = np.ascontiguousarray(self.rest_positions if rest else self.positions)
        n = xyz.shape[0]
        mark = np.zeros(n, np.uint8)
        count = ctypes.c_int(0)
        axes = ctypes.c_uint(7)
        buf = ctypes.create_string_buffer(_lib.ERROR_SIZE)
        st = self._lib.fbf_select_vertices(spec.encode(), n, dptr(xyz), up_axis,
                                           mark.ctypes.data_as(ctypes.POINTER(ctypes.c_ubyte)),
                                           ctypes.byref(count),
                                           ctypes.byref(axes) if allow_axes else None,
                                           buf, _lib.ERROR_SIZE)
        if st != 0:
            raise make_error(st, f"selection {spec!r}: " + buf.value.decode(errors="replace"))
        return np.flatnonzero(mark).astype(np.intc), int(axes.value)

    def select(self, spec: str, up: AxesLike = "z", rest: bool = False) -> np.ndarray:
        """The vertices (ascending int32 indices) a selection of the command line's words takes
        (``fbf_select_vertices``, the grammar of ``fiberfluid run --fix``): ``"top"``,
        ``"bottom=0.1"`` (within 10 % of the extent along ``up``), ``"z>15.6"``, ``"x<-3&y>0"``
        (all terms hold), ``"index:0,5,7-9"``, ``"nearest:x,y,z"``, ``"all"``; an axes suffix
        (``":xy"``) is allowed and ignored here (:meth:`fix` reads it). Of the current shape
        (``rest=True``: the rest shape, as the command line). Taking no vertex is not an error
        (an empty array). A bad spec raises :class:`fiberfluid.InvalidArgumentError`."""
        return self._select(spec, up, rest, True)[0]

    def record(self) -> _results.History:
        """A :class:`fiberfluid.History` recording this body: ``with body.record() as h:``
        writes row 0 now and a row after each successful :meth:`step` until the block ends;
        ``h.frame()`` then gives the table. Set ``h.load`` before a step to record a load."""
        return _results.History(self)

    def ramp(self, steps: int, gravity: Optional[ArrayLike] = None,
             moves: Any = None, increments: int = 1, progress: bool = False,
             forces: Any = None, grabs: Any = None) -> _results.History:
        """Ramps the loads over ``steps`` steps exactly as ``fiberfluid run --steps`` does, and
        returns the :class:`fiberfluid.History` (``load`` = s/steps).

        At step s of S: the acceleration ``gravity[k] * s / S`` (when ``gravity`` is given),
        each tool at ``p0[k] + move[k] * s / S`` with its rotation kept (``p0``: its target
        position when the ramp starts; every tool of the body gets its pose set each step,
        those without a move at p0), then :meth:`step` (``increments``). ``progress=True``
        shows the steps (tqdm, or a line on stderr). ``moves``:
        ``{tool: (dx, dy, dz)}`` or a sequence in the order of :attr:`tools`. ``forces``
        (``--force SEL=FX,FY,FZ``): ``{selection: (fx, fy, fz)}``, the selection a
        :meth:`select` spec of the rest shape, indices or a mask; each selected vertex gets
        that force at the end (the sum where selections overlap), ``f * s / S`` at step s.
        ``grabs`` (``--grab-move``): ``{grab_id: (dx, dy, dz)}`` for grabs made with
        :meth:`grab`, moved by ``d * s / S``. The same operations in the same order as the
        command line, so the same press gives the same history bit for bit.

        Ctrl-C stops the ramp at the step it cancels (that step rolls back) and a failed step
        (:class:`fiberfluid.DivergedError`, ...) or a callback's exception stops it too: the
        exception raised (``KeyboardInterrupt``, the :class:`fiberfluid.Error`, the callback's)
        carries the History of the rows recorded before it as ``exc.history``, and the body
        is left at the last step that succeeded::

            try:
                h = body.ramp(50, gravity=(0, 0, -10))
            except (KeyboardInterrupt, fiberfluid.Error) as e:
                h = e.history  # rows 0 .. the last step done
        """
        S = integer(steps, "steps")
        if S < 1:
            raise ValueError("steps must be >= 1")
        g = None if gravity is None else [float(x) for x in vec3(gravity, "gravity")]
        tools = self.tools
        move = {t: (0.0, 0.0, 0.0) for t in tools}
        if isinstance(moves, dict):
            for t, m in moves.items():
                if t not in move:
                    raise ValueError(f"moves: {t!r} is not a tool of this body")
                move[t] = tuple(float(x) for x in vec3(m, "move"))
        elif moves is not None:
            ms = list(moves)
            if len(ms) > len(tools):
                raise ValueError(f"moves: {len(ms)} moves for {len(tools)} tools")
            for t, m in zip(tools, ms):
                move[t] = tuple(float(x) for x in vec3(m, "move"))
        start = {t: ([float(x) for x in t.position], t.rotation) for t in tools}
        loads = (self._ramp_forces(forces), self._ramp_grabs(grabs))
        shown = _results.StepProgress(S, "ramp") if progress else None
        try:
            with self.record() as h:
                h.load = 0 / S
                h._rows[-1][1] = h.load
                try:
                    self._ramp_steps(h, S, g, tools, start, move, loads, increments, shown)
                except BaseException as e:  # Ctrl-C, a failed step, a callback's exception
                    e.history = h  # type: ignore[attr-defined]  # the rows so far, for the caller
                    raise
        finally:
            if shown is not None:
                shown.close()
        return h

    def _ramp_forces(self, forces: Any) -> Optional[Tuple[np.ndarray, np.ndarray]]:
        """The ramp's end forces as the command line sums them: (vertices, K×3) or None."""
        if not forces:
            return None
        if not isinstance(forces, dict):
            raise TypeError("forces: a dict {selection: (fx, fy, fz)}")
        target = np.zeros((self.vertex_count, 3))
        taken = np.zeros(self.vertex_count, dtype=bool)
        for where, f in forces.items():
            idx = self.select(where, rest=True) if isinstance(where, str) else \
                vertex_indices(where, self.vertex_count)
            if idx.size == 0:
                raise ValueError(f"forces: {where!r} selects no vertex")
            target[idx] += np.asarray(vec3(f, "force"), dtype=float)
            taken[idx] = True
        verts = np.nonzero(taken)[0].astype(np.int32)
        return verts, target[verts]

    def _ramp_grabs(self, grabs: Any) -> List[Tuple[int, List[float]]]:
        if not grabs:
            return []
        if not isinstance(grabs, dict):
            raise TypeError("grabs: a dict {grab_id: (dx, dy, dz)}")
        return [(integer(gid, "grab"), [float(x) for x in vec3(d, "grab move")])
                for gid, d in grabs.items()]

    def _ramp_steps(self, h: _results.History, S: int, g: Optional[List[float]], tools: List["Tool"],
                    start: Dict["Tool", Any], move: Dict["Tool", Any], loads: Any, increments: int,
                    shown: Optional[_results.StepProgress]) -> None:
        forces, grabs = loads
        for s in range(1, S + 1):  # cli/run.c targets(): gravity, forces, tools, grabs
            if g is not None:
                self.set_acceleration([g[0] * s / S, g[1] * s / S, g[2] * s / S])
            if forces is not None:
                self.set_forces(forces[0], forces[1] * s / S)
            for t in tools:
                p0, q0 = start[t]
                m = move[t]
                t.set_pose([p0[0] + m[0] * s / S, p0[1] + m[1] * s / S, p0[2] + m[2] * s / S], q0)
            for gid, d in grabs:
                self.move_grab(gid, [d[0] * s / S, d[1] * s / S, d[2] * s / S])
            h.load = s / S
            self.step(increments)
            if shown is not None:
                shown.update(s, S)

    @property
    def fields(self) -> Dict[str, np.ndarray]:
        """The point fields: ``displacement`` (N×3), ``displacement_magnitude`` (|u|, N),
        ``contact_force``, ``reaction``, ``applied_force`` (N×3) and ``fixed`` (N, the axis
        bits x=1 y=2 z=4)."""
        return _results.fields(self)

    def to_pyvista(self) -> Any:
        """The current shape as a ``pyvista.PolyData``: the :attr:`fields` as point arrays and
        ``P``, ``V``, ``V0``, ``V/V0`` as field data. Needs ``pip install pyvista``."""
        return _results.to_pyvista(self)

    def save(self, path: Any) -> Any:
        """Writes the current shape by the extension of ``path`` and returns its Path: ``.obj``
        (the shape), ``.vtp`` (VTK XML PolyData with the :attr:`fields` and P, V, V/V0 as field
        data; written by the package, no PyVista needed), ``.vtk`` (legacy VTK, the point fields),
        ``.ply`` (positions, displacement, |u|). Missing folders are made; a failure raises
        :class:`fiberfluid.FileError` ("cannot write out/x.vtp: Permission denied")."""
        return _results.save(self, path)

    def plot(self, scalars: str = "displacement_magnitude", show: bool = True, **kwargs: Any) -> Any:
        """Shows the body coloured by a point field (default |u|): PyVista when installed
        (returns the Plotter), else matplotlib (returns the Figure). ``show=False`` builds it
        without showing (off screen)."""
        return _results.plot(self, scalars=scalars, show=show, **kwargs)

    def _repr_html_(self) -> str:
        return _results.body_html(self)

    def to_mesh(self) -> Mesh:
        """The current shape as a :class:`Mesh` (``fbf_body_to_mesh``)."""
        m = _lib.MeshStruct()
        self._call(self._lib.fbf_body_to_mesh, None, ctypes.byref(m))
        return _take(self._lib, m)

    # ---- tools ------------------------------------------------------------------------------
    @property
    def tools(self) -> List["Tool"]:
        """The tools added and not removed."""
        return list(self._tools.values())

    def add_tool(self, shape: Union[str, ToolShape], **fields: Any) -> "Tool":
        """Adds a rigid convex tool, acting from the next step (``fbf_body_add_tool``).

        ``shape``: ``"plane"`` (the solid half-space z <= 0 of its frame), ``"box"``
        (``half_extents``), ``"sphere"`` (``radius``), ``"capsule"`` and ``"cylinder"``
        (``radius``, ``half_length``), ``"hull"`` (``points``, K×3, K >= 4) or ``"support"``
        (``support``, a callable dir -> farthest point, both 3-vectors in the tool frame, and
        ``center``, a point inside). Pose: ``position`` (3) and ``rotation`` (unit quaternion
        x, y, z, w; default 0 0 0 1); ``friction``: ``"none"`` or ``"stick"``.
        """
        return Tool(self, shape, **fields)

    def haptic(self, tool: "Tool") -> "Haptic":
        """A haptic for ``tool`` (``fbf_body_haptic_begin``): :meth:`Haptic.force` at the
        device's rate, from any one thread, while :meth:`Haptic.sync` steps the body at the
        frame's (fiberfluid.h, "Haptics"). Close it (or use ``with``) before the body."""
        return Haptic(self, tool)


class Haptic:
    """The two-rate haptic loop on one tool (made by :meth:`Body.haptic`): ``force`` solves the
    contact of the last synchronised model at a pose in microseconds without touching the body,
    ``sync`` steps the body to the device's last pose and publishes the next model."""

    def __init__(self, body: Body, tool: "Tool") -> None:
        if tool.body is not body:
            raise ValueError("the tool belongs to another body")
        self.body = body
        self.tool = tool
        self._ptr = ctypes.c_void_p()
        body._call(body._lib.fbf_body_haptic_begin, tool.id, ctypes.byref(self._ptr))
        self._force = np.zeros(3)
        self._torque = np.zeros(3)
        body._haptics.append(self)

    @property
    def _p(self) -> ctypes.c_void_p:
        if not self._ptr:
            raise ValueError("operation on a closed fiberfluid.Haptic")
        return self._ptr

    def force(self, position: ArrayLike,
              rotation: Optional[ArrayLike] = None) -> Tuple[np.ndarray, np.ndarray]:
        """The force on the tool and its torque about the tool frame's origin with the tool at
        this pose (``fbf_haptic_force``); the pose is kept for the next :meth:`sync`."""
        p = vec3(position, "position")
        q = None if rotation is None else np.ascontiguousarray(
            real_array(rotation, "rotation", (4,)), np.float64)
        st = self.body._lib.fbf_haptic_force(self._p, dptr(p), None if q is None else dptr(q),
                                             dptr(self._force), dptr(self._torque))
        if st != 0:
            raise make_error(Status(st), "fbf_haptic_force: bad pose (not finite, or not a "
                             "unit quaternion)")
        return self._force.copy(), self._torque.copy()

    def sync(self) -> None:
        """Steps the body to the device's last pose and publishes the next contact model
        (``fbf_haptic_sync``)."""
        st = self.body._lib.fbf_haptic_sync(self._p)
        if st != 0:  # the message is the body's
            raise _error_of(self.body._lib, self.body._h, st)

    @property
    def info(self) -> HapticInfo:
        """What the last :meth:`force` did (:class:`HapticInfo`)."""
        i = _lib.HapticInfoStruct()
        self.body._lib.fbf_haptic_get_info(self._p, ctypes.byref(i))
        return HapticInfo(i.candidates, i.active, i.changes, bool(i.exact), i.model,
                          i.penetration, np.array(i.correction[:]))

    def close(self) -> None:
        """Frees the haptic (idempotent); the body and the tool stay."""
        if self._ptr:
            self.body._lib.fbf_haptic_end(self._ptr)
            self._ptr = ctypes.c_void_p()
            if self in self.body._haptics:
                self.body._haptics.remove(self)

    @property
    def closed(self) -> bool:
        """Whether the haptic loop has ended (:meth:`close`)."""
        return not self._ptr

    def __enter__(self) -> "Haptic":
        self._p
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # the interpreter is shutting down
            pass

    def __reduce__(self) -> Any:
        raise TypeError("a fiberfluid.Haptic belongs to its Body and cannot be pickled")


class Tool:
    """A rigid tool of a :class:`Body` (made by :meth:`Body.add_tool`)."""

    def __init__(self, body: Body, shape: Union[str, ToolShape], **fields: Any) -> None:
        lib = body._lib
        d = _lib.new_tool_def(lib)
        self.body = body
        self.shape = ToolShape.coerce(shape, "shape")
        self._keep: List[Any] = []
        self._exc: Optional[BaseException] = None
        d.shape = int(self.shape)
        for name, value in fields.items():
            if name in ("half_extents", "center", "position"):
                getattr(d, name)[:] = list(vec3(value, name))
            elif name == "rotation":
                d.rotation[:] = list(real_array(value, "rotation", (4,)))
            elif name in ("radius", "half_length"):
                setattr(d, name, real(value, name))
            elif name == "friction":
                d.friction = int(Friction.coerce(value, "friction"))
            elif name == "points":
                pts = real_array(value, "points", (-1, 3))
                self._keep.append(pts)
                d.points = dptr(pts)
                d.point_count = pts.shape[0]
            elif name == "support":
                if not callable(value):
                    raise TypeError("support must be a callable dir -> point")
                cb = self._support_trampoline(value)
                self._keep.append(cb)
                d.support = cb
            else:
                raise TypeError(f"add_tool() got an unexpected keyword argument {name!r}")
        if self.shape == ToolShape.HULL and "points" not in fields:
            raise TypeError("add_tool('hull') needs points (K×3)")
        if self.shape == ToolShape.SUPPORT and "support" not in fields:
            raise TypeError("add_tool('support') needs support (a callable dir -> point)")
        self._rotation = np.array(d.rotation[:])
        self._position = np.array(d.position[:])
        tid = ctypes.c_int(-1)
        h = body._h
        st = lib.fbf_body_add_tool(h, ctypes.byref(d), ctypes.byref(tid))
        exc = self._pop_exception()
        if st != 0:
            err = _error_of(lib, h, st)
            if exc is not None:
                raise exc from err
            raise err
        if exc is not None:  # the C side took the tool, but the callback failed: undo
            lib.fbf_body_remove_tool(h, tid.value)
            body._cbs.keep.extend(self._keep)
            raise exc
        self._id: Optional[int] = tid.value
        body._tools[tid.value] = self

    def _support_trampoline(self, fn: Callable[[np.ndarray], Any]) -> Any:
        ref = weakref.ref(self)

        def support(direction: Any, out: Any, user: Any) -> None:
            try:
                p = np.asarray(fn(np.array([direction[0], direction[1], direction[2]])), dtype=np.float64)
                if p.shape != (3,):
                    raise ValueError(f"support function returned shape {p.shape}, not (3,)")
                out[0], out[1], out[2] = float(p[0]), float(p[1]), float(p[2])
            except BaseException as e:  # noqa: B902
                out[0] = out[1] = out[2] = math.nan
                t = ref()
                if t is not None and t._exc is None:
                    t._exc = e

        return _lib.SupportFn(support)

    def _pop_exception(self) -> Optional[BaseException]:
        e, self._exc = self._exc, None
        return e

    @property
    def id(self) -> int:
        """The tool's number in its body."""
        if self._id is None:
            raise ValueError("operation on a removed fiberfluid.Tool")
        return self._id

    @property
    def removed(self) -> bool:
        """Whether the tool was removed (or its body closed)."""
        return self._id is None

    @property
    def position(self) -> np.ndarray:
        """The target position last set."""
        return self._position.copy()

    @property
    def rotation(self) -> np.ndarray:
        """The target rotation last set (quaternion x, y, z, w)."""
        return self._rotation.copy()

    def set_pose(self, position: ArrayLike, rotation: Optional[ArrayLike] = None) -> None:
        """Target pose, reached over the next step (positions interpolated, rotations by slerp);
        ``rotation`` None keeps the current target rotation."""
        p = vec3(position, "position")
        q = self._rotation if rotation is None else real_array(rotation, "rotation", (4,))
        q = np.ascontiguousarray(q, np.float64)
        self.body._call(self.body._lib.fbf_body_set_tool_pose, self.id, dptr(p), dptr(q))
        self._position, self._rotation = p.copy(), q.copy()

    def remove(self) -> None:
        """Removes the tool; its contact forces are released over the next step. Idempotent."""
        if self._id is None:
            return
        self.body._call(self.body._lib.fbf_body_remove_tool, self._id)
        del self.body._tools[self._id]
        self.body._cbs.keep.extend(self._keep)  # the C side may hold them until the body dies
        self._id = None

    @property
    def pose(self) -> Tuple[np.ndarray, np.ndarray]:
        """The position and rotation (x, y, z, w) the last step reached
        (``fbf_body_get_tool_pose``)."""
        p, q = np.zeros(3), np.zeros(4)
        self.body._call(self.body._lib.fbf_body_get_tool_pose, self.id, dptr(p), dptr(q))
        return p, q

    @property
    def force(self) -> Tuple[np.ndarray, np.ndarray]:
        """The body's net force on the tool and its torque about the tool frame's origin after
        the last step (``fbf_body_get_tool_force``)."""
        f, t = np.zeros(3), np.zeros(3)
        self.body._call(self.body._lib.fbf_body_get_tool_force, self.id, dptr(f), dptr(t))
        return f, t

    @property
    def contact(self) -> ToolContact:
        """What the tool does to the body after the last step (:class:`ToolContact`)."""
        c = _lib.ToolContactStruct()
        self.body._call(self.body._lib.fbf_body_get_tool_contact, self.id, ctypes.byref(c))
        return ToolContact(np.array(c.force[:]), c.area, c.mean_pressure, c.active_vertices, c.iterations)

    def __reduce__(self) -> Any:
        raise TypeError("a fiberfluid.Tool belongs to its Body and cannot be pickled or copied")

    # ---- a context manager: leaving the block removes the tool ----------------------------
    def __enter__(self) -> "Tool":
        self.id
        return self

    def __exit__(self, *exc: Any) -> None:
        if not self.removed and not self.body.closed:
            self.remove()

    def _repr_html_(self) -> str:
        return _results.tool_html(self)

    # ---- common placements (the command line's plane:z=min, plane:z=max+0.01) -------------
    @classmethod
    def plane(cls, body: Body, point: ArrayLike, normal: ArrayLike, **fields: Any) -> "Tool":
        """A plane tool through ``point`` whose solid lies behind ``normal`` (the normal points
        out of the solid, toward the body), rotated as the command line rotates
        ``plane:point=...,normal=...`` (the shortest turn of +z onto the normal)."""
        n = [float(x) for x in vec3(normal, "normal")]
        if not math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) > 0:
            raise ValueError("normal must not be zero")
        return cls(body, "plane", position=[float(x) for x in vec3(point, "point")],
                   rotation=plane_rotation(n), **fields)

    @classmethod
    def plane_below(cls, body: Body, gap: float = 0.0, axis: str = "z", **fields: Any) -> "Tool":
        """A plane under the body: at its lowest coordinate along ``axis`` minus ``gap``, its
        solid below, pushing along +axis (``fiberfluid run --tool plane:z=min``; ``gap`` d is
        ``plane:z=min-d``). Placed on the body's current shape."""
        d = real(gap, "gap")
        return cls._anchored(body, axis, -1, -d if d else 0.0, fields)  # min-0 is min + 0.0

    @classmethod
    def plane_above(cls, body: Body, gap: float = 0.0, axis: str = "z", **fields: Any) -> "Tool":
        """A plane over the body: at its highest coordinate along ``axis`` plus ``gap``, pushing
        along -axis (``--tool plane:z=max+0.01`` is ``Tool.plane_above(body, 0.01)``)."""
        return cls._anchored(body, axis, 1, real(gap, "gap"), fields)

    @classmethod
    def _anchored(cls, body: Body, axis: str, side: int, offset: float,
                  fields: Dict[str, Any]) -> "Tool":
        a = _up_axis(axis)
        xyz = body.positions[:, a]
        point = [0.0, 0.0, 0.0]
        point[a] = float(xyz.min() if side < 0 else xyz.max()) + offset
        normal = [0.0, 0.0, 0.0]
        normal[a] = float(-side)  # out of the solid, toward the body
        return cls.plane(body, point, normal, **fields)


def plane_rotation(normal: Sequence[float]) -> List[float]:
    """The unit quaternion (x, y, z, w) taking the frame's +z onto ``normal``, computed as the
    command line computes it (cli/tools.c, rotation_to), to the bit."""
    n0, n1, n2 = (float(v) for v in normal)
    length = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    n = (n0 / length, n1 / length, n2 / length)
    w = 1 + n[2]
    if w < 1e-12:  # n = -z: half a turn about x
        return [1.0, 0.0, 0.0, 0.0]
    q = [-n[1], n[0], 0.0, w]  # (z x n, 1 + z.n), normalised
    s = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[3] * q[3])
    return [q[0] / s, q[1] / s, 0.0, q[3] / s]

    def __repr__(self) -> str:
        state = "removed" if self._id is None else f"id {self._id}"
        return f"<fiberfluid.Tool {self.shape.name.lower()} ({state})>"
