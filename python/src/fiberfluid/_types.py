"""Enums, the exception hierarchy and the small result records."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple, Type, Union

import numpy as np


class Status(enum.IntEnum):
    """``fbf_status``: the result of every C call (0 is success)."""

    OK = 0
    INVALID_ARGUMENT = 1  #: NULL pointer, count or index out of range, non-positive constant
    NOMEM = 2  #: an allocation failed; nothing leaked, nothing changed
    BAD_MESH = 3  #: open, degenerate, repeated or inward-oriented triangles
    SINGULAR = 4  #: too few fixed degrees of freedom (rigid motion)
    NOT_FINITE = 5  #: NaN or infinity in an input or a result
    IO = 6  #: a file could not be read or written, or does not parse
    UNSUPPORTED = 7  #: asked for something this build does not have
    CANCELLED = 8  #: the progress callback asked to stop; the step rolled back
    DIVERGED = 9  #: an increment left a shape that is no longer a body; the step rolled back


class _Choice(enum.IntEnum):
    """An IntEnum that also accepts its members' names, case-insensitively, as strings."""

    @classmethod
    def coerce(cls, value: Union[str, int, "_Choice"], what: str) -> "_Choice":
        """The member ``value`` names (a member, its int value or its name as a string)."""
        if isinstance(value, cls):
            return value
        if isinstance(value, str):
            key = value.strip().upper().replace("-", "_").replace(" ", "_")
            try:
                return cls[key]
            except KeyError:
                pass
            choices = ", ".join(repr(m.name.lower()) for m in cls)
            raise ValueError(f"{what}: {value!r} is not one of {choices}")
        if isinstance(value, (bool, float)) or not isinstance(value, (int, np.integer)):
            raise TypeError(
                f"{what} must be a fiberfluid.{cls.__name__}, its name or its value, "
                f"not {type(value).__name__}"
            )
        try:
            return cls(int(value))
        except ValueError:
            raise ValueError(f"{what}: {value} is not a fiberfluid.{cls.__name__} value") from None


class Mode(_Choice):
    """``fbf_mode``: the rest shape's matrix (LINEAR) or the current one's (NONLINEAR)."""

    LINEAR = 0
    NONLINEAR = 1


class Model(_Choice):
    """``fbf_model``: what the body is made of (since 0.6.0). FIBERS, the paper's fibers around
    an incompressible fluid (``young``, ``surface_tension``); ELASTIC, a linearly elastic solid by
    boundary elements on the same surface (``elastic_modulus``, ``poisson_ratio``; linear mode).
    ``"fibers"`` and ``"elastic"`` as strings."""

    FIBERS = 0
    ELASTIC = 1


class Solver(_Choice):
    """``fbf_solver``: how the linear system is solved (all agree to rounding)."""

    AUTO = 0
    DENSE_LU = 1
    BLOCK = 2
    SPARSE = 3
    SPARSE_LU = 4


class BC(_Choice):
    """``fbf_bc``: how a fixed degree of freedom is imposed."""

    PENALTY = 0
    ELIMINATE = 1


class Volume(_Choice):
    """``fbf_volume``: how the fluid keeps its volume."""

    EXACT = 0
    PAPER = 1


class Stepping(_Choice):
    """``fbf_stepping``: how an increment follows the load."""

    MIDPOINT = 0
    EULER = 1


class ToolShape(_Choice):
    """``fbf_tool_shape``: the shape of a rigid tool."""

    PLANE = 0
    BOX = 1
    SPHERE = 2
    CAPSULE = 3
    CYLINDER = 4
    HULL = 5
    SUPPORT = 6


class Friction(_Choice):
    """``fbf_friction``: frictionless (NONE) or sticking (STICK) contact."""

    NONE = 0
    STICK = 1


class GrabFalloff(_Choice):
    """``fbf_grab_falloff``: the weights of a grab's vertices (``Body.grab``): SMOOTH
    ``(1 - (r/R)^2)^2``, RIGID 1."""

    SMOOTH = 0
    RIGID = 1


class Axis(enum.IntFlag):
    """``FBF_AXIS_*`` bits of a fix."""

    NONE = 0
    X = 1
    Y = 2
    Z = 4
    ALL = 7


class Error(Exception):
    """A fiberfluid call failed.

    ``status`` is the :class:`Status`, ``message`` the library's message
    (``fbf_body_get_last_error``, or the error buffer of a create or a load; the status's
    sentence when the library gave none). On failure the body is exactly as it was before the
    call.
    """

    status: Status
    message: str

    def __init__(self, status: Union[Status, int], message: str = "") -> None:
        self.status = Status(status)
        self.message = message
        super().__init__(status, message)

    def __str__(self) -> str:
        return f"{self.message} [{self.status.name}]" if self.message else self.status.name

    def __reduce__(self):  # picklable, also as a subclass (ProcessPoolExecutor)
        return (make_error, (int(self.status), self.message))


class InvalidArgumentError(Error):
    """Status.INVALID_ARGUMENT: a count or index out of range, a non-positive constant, ..."""


class NoMemoryError(Error):
    """Status.NOMEM: an allocation failed."""


class BadMeshError(Error):
    """Status.BAD_MESH: open, degenerate, repeated or inward-oriented triangles."""


class SingularError(Error):
    """Status.SINGULAR: too few fixed degrees of freedom (a rigid motion is free)."""


class NotFiniteError(Error):
    """Status.NOT_FINITE: NaN or infinity in an input or a result."""


class FileError(Error):
    """Status.IO: a file could not be read or written, or does not parse."""


class UnsupportedError(Error):
    """Status.UNSUPPORTED: this build of the library does not have it."""


class CancelledError(Error):
    """Status.CANCELLED: the progress callback stopped the step (it rolled back)."""


class DivergedError(Error):
    """Status.DIVERGED: an increment left a shape that is no longer a body (rolled back)."""


ERROR_CLASSES: Dict[Status, Type[Error]] = {
    Status.INVALID_ARGUMENT: InvalidArgumentError,
    Status.NOMEM: NoMemoryError,
    Status.BAD_MESH: BadMeshError,
    Status.SINGULAR: SingularError,
    Status.NOT_FINITE: NotFiniteError,
    Status.IO: FileError,
    Status.UNSUPPORTED: UnsupportedError,
    Status.CANCELLED: CancelledError,
    Status.DIVERGED: DivergedError,
}


def make_error(status: int, message: str) -> Error:
    """The Error subclass for ``status`` (a status this package does not know: plain Error),
    the message's C identifiers in Python terms (``FBF_MODE_NONLINEAR`` -> ``mode="nonlinear"``)."""
    from ._results import python_terms  # here: _results imports this module

    message = python_terms(message)
    try:
        st = Status(status)
    except ValueError:  # a newer library's code
        e = Error.__new__(Error)
        e.status, e.message = status, message  # type: ignore[assignment]
        Exception.__init__(e, status, message)
        return e
    return ERROR_CLASSES.get(st, Error)(st, message)


@dataclass(frozen=True)
class StepStats:
    """``fbf_step_stats``: what the last step did (of a failed step, what it did before failing)."""

    increments: int  #: increments accepted
    rejected: int  #: increments taken again at half the size (tolerance > 0)
    volume_iterations: int  #: Newton iterations on the volume, summed over the increments
    refactorizations: int  #: matrix factorizations
    max_error: float  #: largest error estimate of an accepted increment (0: none computed)
    volume_error: float  #: (V - V_target) / V_target after the step
    krylov_iterations: int  #: conjugate-gradient iterations (nonlinear mode)
    column_solves: int  #: solves done as combinations of cached columns
    #: vertices inside a tool that no tool may push (fixed in all axes, or the tool tangent to
    #: their free axes): their supports hold them there (since 0.6.0)
    tool_blocked_vertices: int
    tool_blocked_depth: float  #: the deepest of them inside its tool (0: none)


@dataclass(frozen=True)
class Timings:
    """``fbf_timings``: wall-clock seconds of the last step, summed over its increments."""

    assembly: float  #: building the matrix and right-hand sides
    factor: float  #: factorizations
    solve: float  #: back-substitutions and updates


@dataclass(frozen=True)
class ToolContact:
    """``fbf_tool_contact``: what a tool does to the body after the last step."""

    force: np.ndarray = field(repr=True)  #: (3,) force on the tool, from the body
    area: float = 0.0  #: sum of |S_i| over the active vertices
    mean_pressure: float = 0.0  #: |force| / area (0 without contact)
    active_vertices: int = 0  #: vertices the tool pushes
    iterations: int = 0  #: active-set iterations of the last increment


@dataclass(frozen=True)
class HapticInfo:
    """``fbf_haptic_info``: what the last :meth:`Haptic.force` did."""

    candidates: int  #: rows of the model in use
    active: int  #: rows the tick's solution pushes
    changes: int  #: rows that joined or left the active set in the tick
    exact: bool  #: the tick's contact problem was solved exactly
    model: int  #: the number of the model in use (1 after begin, +1 per sync)
    penetration: float  #: the deepest a candidate is left inside the tool (0 when exact)
    correction: np.ndarray = field(repr=True)  #: (3,) the handover's blend in the force


#: ``FBF_SLIVER_RADIUS_RATIO``, ``FBF_CREASE_ANGLE``, ``FBF_FOLD_BACK_ANGLE`` (degrees).
SLIVER_RADIUS_RATIO = 0.1
CREASE_ANGLE = 60.0
FOLD_BACK_ANGLE = 120.0


@dataclass(frozen=True)
class MeshQuality:
    """``fbf_mesh_quality_report``: slivers, creases and fold-backs (:meth:`Mesh.quality`).

    Warnings, not problems: a Body accepts such a mesh, but a step may find it hard. A sliver is
    a triangle of radius ratio 2r/R below ``SLIVER_RADIUS_RATIO`` (0.1; 1 is equilateral), a
    crease an edge whose two triangles' normals make more than ``CREASE_ANGLE`` (60) degrees, a
    fold-back one of more than ``FOLD_BACK_ANGLE`` (120: near-folded at rest; counted in the
    creases too). Only the sound triangles and the edges of two of them, run opposite ways, are
    measured. Indices are 0-based; a worst index is -1 when nothing was measured.
    """

    measured_triangles: int  #: sound triangles
    slivers: int  #: of those, radius ratio below SLIVER_RADIUS_RATIO
    worst_triangle: int  #: the one of the lowest radius ratio (-1: none)
    worst_radius_ratio: float  #: its radius ratio (1 when none)
    worst_triangle_area: float  #: its area
    median_area: float  #: of the measured triangles
    measured_edges: int  #: edges of two sound triangles that run it opposite ways
    creases: int  #: of those, normals more than CREASE_ANGLE degrees apart
    fold_backs: int  #: of those, more than FOLD_BACK_ANGLE degrees apart
    worst_edge: Tuple[int, int]  #: the edge of the largest angle (vertices, lower first)
    worst_edge_triangles: Tuple[int, int]  #: its two triangles
    worst_edge_angle: float  #: degrees
    message: str  #: the warnings as a sentence ("" when there are none)

    @property
    def warnings(self) -> bool:
        """Whether there is a sliver or a crease (a fold-back is a crease)."""
        return bool(self.slivers or self.creases)


@dataclass(frozen=True)
class MeshReport:
    """``fbf_mesh_report``: every problem of a mesh, counted (:meth:`Mesh.check`).

    ``ok`` is true when nothing is counted and a Body accepts the mesh; ``status`` is
    ``Status.OK`` or ``Status.BAD_MESH``; ``message`` names the first problem ("" when ok).
    """

    status: Status
    vertex_count: int
    triangle_count: int
    nonfinite_vertices: int  #: a coordinate NaN or infinite
    bad_indices: int  #: triangles naming a vertex outside 0..N-1
    repeated_vertex_triangles: int  #: triangles naming one vertex twice
    degenerate_triangles: int  #: zero area
    duplicate_triangles: int  #: the same three vertices as an earlier triangle
    unused_vertices: int  #: no triangle names them
    coincident_vertices: int  #: used vertices within merge_tolerance of an earlier one
    boundary_edges: int  #: edges of one triangle (holes)
    nonmanifold_edges: int  #: edges of more than two triangles
    misoriented_edges: int  #: edges whose two triangles traverse them the same way
    components: int  #: connected pieces (by shared edges)
    volume: float  #: signed enclosed volume; < 0: inward
    first_problem_triangle: int  #: -1 if none
    first_problem_vertex: int  #: -1 if none
    message: str  #: the first problem as a sentence
    #: slivers, creases and fold-backs (:meth:`Mesh.quality`): warnings that do not change ``ok``
    quality: Optional[MeshQuality] = None

    @property
    def ok(self) -> bool:
        """Whether the mesh has no problem (a Body accepts it)."""
        return self.status == Status.OK
