"""fiberfluid: soft tissue as a closed surface of elastic fibers filled with incompressible fluid.

Python bindings (ctypes) of the fiberfluid C library (the Costa method; Sardinha, Oyama, Maroja
and Costa, Source Code Biol. Med. 11:7, 2016)::

    import fiberfluid as ff
    mesh = ff.Mesh.icosphere(2, 1.0)
    with ff.Body(mesh, young=3.0, surface_tension=3.0, density=1.0) as body:
        body.fix(mesh.positions[:, 2] >= 0.8)          # hang it by its cap
        body.set_acceleration([0, 0, -10])
        body.step(10)
        print(body.pressure, body.volume, body.positions.shape)

Every index is 0-based. Arrays come back as new numpy arrays (positions N×3 float64). A failed
call raises :class:`Error` (``.status``, ``.message``) and changes nothing. The shared library is
found at first use: ``$FIBERFLUID_LIBRARY``, the copy bundled in the package, then
``ctypes.util.find_library("fiberfluid")``.
"""

import typing as _t

from . import _lib
from ._body import Body, Haptic, Tool, parse_axes, plane_rotation
from ._results import History, python_terms
from ._lib import LibraryNotFoundError, LibraryVersionError
from ._mesh import Mesh
from ._types import (
    BC,
    Axis,
    BadMeshError,
    CancelledError,
    DivergedError,
    Error,
    FileError,
    Friction,
    GrabFalloff,
    InvalidArgumentError,
    MeshQuality,
    MeshReport,
    Mode,
    Model,
    NoMemoryError,
    NotFiniteError,
    SingularError,
    Solver,
    Status,
    StepStats,
    Stepping,
    Timings,
    HapticInfo,
    ToolContact,
    ToolShape,
    UnsupportedError,
    Volume,
)
from ._types import CREASE_ANGLE, FOLD_BACK_ANGLE, SLIVER_RADIUS_RATIO
from . import sweep  # loads no C library (the first Mesh or Body does)

#: The package's version: that of the C header it wraps.
__version__ = _lib.HEADER_VERSION_STRING

#: ``FBF_ERROR_SIZE``.
ERROR_SIZE = _lib.ERROR_SIZE

__all__ = [
    "Axis", "BC", "BadMeshError", "Body", "CancelledError", "DivergedError", "Error",
    "FileError", "Friction", "GrabFalloff", "Haptic", "HapticInfo", "InvalidArgumentError", "LibraryNotFoundError",
    "LibraryVersionError", "Mesh", "MeshQuality", "MeshReport", "Mode", "Model", "NoMemoryError",
    "NotFiniteError", "SingularError",
    "Solver", "Status", "StepStats", "Stepping", "Timings", "Tool", "ToolContact", "ToolShape",
    "UnsupportedError", "Volume", "ERROR_SIZE", "__version__", "load_library", "library_path",
    "library_version", "solver_available", "solver_name", "status_string", "parse_axes",
    "SLIVER_RADIUS_RATIO", "CREASE_ANGLE", "FOLD_BACK_ANGLE",
    "History", "plane_rotation", "python_terms", "sweep",
]


def load_library(path: _t.Optional[str] = None) -> str:
    """Loads libfiberfluid now (from ``path`` if given, else as at first use) and returns its
    path. Raises :class:`LibraryNotFoundError` or :class:`LibraryVersionError`."""
    return _lib.load(path).path


def library_path() -> str:
    """The path (or name) of the libfiberfluid in use."""
    return _lib.load().path


def library_version() -> str:
    """``fbf_version_string()`` of the library in use, e.g. ``"0.5.0"``."""
    return _lib.load().version_string


def status_string(status: _t.Union[Status, int]) -> str:
    """``fbf_status_string``: the library's sentence for a status."""
    return _lib.load().fbf_status_string(int(status)).decode()


def solver_name(solver: _t.Union[Solver, str, int]) -> str:
    """``fbf_solver_name``: "auto", "dense_lu", "block", "sparse" or "sparse_lu"."""
    s = Solver.coerce(solver, "solver")
    return _lib.load().fbf_solver_name(int(s)).decode()


def solver_available(solver: _t.Union[Solver, str, int]) -> bool:
    """``fbf_solver_available``: whether this build has the solver (SPARSE and SPARSE_LU need
    SuiteSparse)."""
    s = Solver.coerce(solver, "solver")
    return bool(_lib.load().fbf_solver_available(int(s)))
