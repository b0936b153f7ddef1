"""Loading libfiberfluid and the ctypes mirror of ``include/fiberfluid.h``.

Everything here is private: the public API is in :mod:`fiberfluid`. The structures below copy the
C declarations field by field, in order; ``tests/test_abi.py`` compiles a C program against the
header and checks every ``sizeof`` and ``offsetof`` against them.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import threading
from ctypes import (
    CFUNCTYPE,
    POINTER,
    Structure,
    c_char_p,
    c_double,
    c_float,
    c_int,
    c_longlong,
    c_size_t,
    c_uint,
    c_uint64,
    c_void_p,
)
from pathlib import Path
from typing import Any, List, Optional

#: The header this package mirrors (``FBF_VERSION_*`` of ``include/fiberfluid.h``).
HEADER_MAJOR, HEADER_MINOR, HEADER_PATCH = 0, 8, 0
HEADER_VERSION_NUMBER = HEADER_MAJOR * 10000 + HEADER_MINOR * 100 + HEADER_PATCH
HEADER_VERSION_STRING = f"{HEADER_MAJOR}.{HEADER_MINOR}.{HEADER_PATCH}"
#: ``FBF_ERROR_SIZE``: every message fits a buffer of this many bytes.
ERROR_SIZE = 256

# C enums are int-sized on every ABI fiberfluid supports (GCC, Clang, MSVC).
c_enum = c_int


class Allocator(Structure):
    """``fbf_allocator`` (frozen within a soname)."""

    _fields_ = [
        ("alloc", CFUNCTYPE(c_void_p, c_size_t, c_void_p)),
        ("free", CFUNCTYPE(None, c_void_p, c_void_p)),
        ("user", c_void_p),
    ]


class MeshStruct(Structure):
    """``fbf_mesh`` (frozen within a soname)."""

    _fields_ = [
        ("vertex_count", c_int),
        ("positions", POINTER(c_double)),
        ("triangle_count", c_int),
        ("triangles", POINTER(c_int)),
        ("allocator", Allocator),
    ]


class MeshReportStruct(Structure):
    """``fbf_mesh_report`` (frozen within a soname; new fields appended)."""

    _fields_ = [
        ("vertex_count", c_int),
        ("triangle_count", c_int),
        ("nonfinite_vertices", c_int),
        ("bad_indices", c_int),
        ("repeated_vertex_triangles", c_int),
        ("degenerate_triangles", c_int),
        ("duplicate_triangles", c_int),
        ("unused_vertices", c_int),
        ("coincident_vertices", c_int),
        ("boundary_edges", c_int),
        ("nonmanifold_edges", c_int),
        ("misoriented_edges", c_int),
        ("components", c_int),
        ("volume", c_double),
        ("first_problem_triangle", c_int),
        ("first_problem_vertex", c_int),
        ("message", ctypes.c_char * ERROR_SIZE),
    ]


class MeshQualityStruct(Structure):
    """``fbf_mesh_quality_report`` (sized: ``fbf_mesh_quality_sized`` is given its size)."""

    _fields_ = [
        ("measured_triangles", c_int),
        ("slivers", c_int),
        ("worst_triangle", c_int),
        ("worst_radius_ratio", c_double),
        ("worst_triangle_area", c_double),
        ("median_area", c_double),
        ("measured_edges", c_int),
        ("creases", c_int),
        ("fold_backs", c_int),
        ("worst_edge", c_int * 2),
        ("worst_edge_triangles", c_int * 2),
        ("worst_edge_angle", c_double),
        ("message", ctypes.c_char * ERROR_SIZE),
    ]


YoungLawFn = CFUNCTYPE(c_double, c_double, c_double, c_void_p)
ProgressFn = CFUNCTYPE(c_int, c_int, c_int, c_void_p)
SupportFn = CFUNCTYPE(None, POINTER(c_double), POINTER(c_double), c_void_p)


class BodyDef(Structure):
    """``fbf_body_def`` of the 0.6.0 header (grows at its end within a soname)."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("header_version", c_int),
        ("vertex_count", c_int),
        ("positions", POINTER(c_double)),
        ("triangle_count", c_int),
        ("triangles", POINTER(c_int)),
        ("young", c_double * 3),
        ("surface_tension", c_double),
        ("density", c_double),
        ("mode", c_enum),
        ("allocator", POINTER(Allocator)),
        ("young_law", YoungLawFn),
        ("young_law_user", c_void_p),
        ("fixed_stiffness", c_double),
        ("solver", c_enum),
        ("bc", c_enum),
        ("fiber_cutoff", c_double),
        ("cull_concave", c_int),
        ("recull_each_step", c_int),
        # Since 0.2.0.
        ("max_increments", c_int),
        ("progress", ProgressFn),
        ("progress_user", c_void_p),
        # Since 0.3.0.
        ("volume", c_enum),
        ("stepping", c_enum),
        ("tolerance", c_double),
        ("max_increment_displacement", c_double),
        # Since 0.4.0.
        ("refactor_iterations", c_int),
        ("column_cache_bytes", c_size_t),
        # Since 0.6.0.
        ("model", c_enum),
        ("elastic_modulus", c_double),
        ("poisson_ratio", c_double),
    ]


class Timings(Structure):
    """``fbf_timings``."""

    _fields_ = [("assembly", c_double), ("factor", c_double), ("solve", c_double)]


class StepStatsStruct(Structure):
    """``fbf_step_stats``."""

    _fields_ = [
        ("increments", c_int),
        ("rejected", c_int),
        ("volume_iterations", c_int),
        ("refactorizations", c_int),
        ("max_error", c_double),
        ("volume_error", c_double),
        ("krylov_iterations", c_int),
        ("column_solves", c_int),
        # Since 0.6.0.
        ("tool_blocked_vertices", c_int),
        ("tool_blocked_depth", c_double),
    ]


class ToolDef(Structure):
    """``fbf_tool_def``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("header_version", c_int),
        ("shape", c_enum),
        ("half_extents", c_double * 3),
        ("radius", c_double),
        ("half_length", c_double),
        ("points", POINTER(c_double)),
        ("point_count", c_int),
        ("support", SupportFn),
        ("center", c_double * 3),
        ("support_user", c_void_p),
        ("position", c_double * 3),
        ("rotation", c_double * 4),
        ("friction", c_enum),
    ]


class ToolContactStruct(Structure):
    """``fbf_tool_contact``."""

    _fields_ = [
        ("force", c_double * 3),
        ("area", c_double),
        ("mean_pressure", c_double),
        ("active_vertices", c_int),
        ("iterations", c_int),
    ]


class HapticInfoStruct(Structure):
    """``fbf_haptic_info``."""

    _fields_ = [
        ("candidates", c_int),
        ("active", c_int),
        ("changes", c_int),
        ("exact", c_int),
        ("model", ctypes.c_long),
        ("penetration", c_double),
        ("correction", c_double * 3),
    ]


# The structures the ABI test compares with the C compiler's layout.
STRUCTS = {
    "fbf_allocator": Allocator,
    "fbf_mesh": MeshStruct,
    "fbf_mesh_report": MeshReportStruct,
    "fbf_mesh_quality_report": MeshQualityStruct,
    "fbf_body_def": BodyDef,
    "fbf_timings": Timings,
    "fbf_step_stats": StepStatsStruct,
    "fbf_tool_def": ToolDef,
    "fbf_tool_contact": ToolContactStruct,
    "fbf_haptic_info": HapticInfoStruct,
}

_body_p = c_void_p
_dp = POINTER(c_double)
_ip = POINTER(c_int)
_up = POINTER(c_uint)
_st = c_enum  # fbf_status

# name: (restype, argtypes). Every one of them is looked up at load; a missing one is reported
# when it is called (see Library.__getattr__).
PROTOTYPES = {
    "fbf_version": (c_int, []),
    "fbf_version_string": (c_char_p, []),
    "fbf_status_string": (c_char_p, [c_enum]),
    "fbf_mesh_load_obj": (_st, [c_char_p, POINTER(Allocator), POINTER(MeshStruct), c_char_p, c_size_t]),
    "fbf_mesh_save_obj": (_st, [c_char_p, POINTER(MeshStruct)]),
    "fbf_mesh_free": (None, [POINTER(MeshStruct)]),
    "fbf_mesh_octahedron": (_st, [c_double, POINTER(Allocator), POINTER(MeshStruct)]),
    "fbf_mesh_icosahedron": (_st, [c_double, POINTER(Allocator), POINTER(MeshStruct)]),
    "fbf_mesh_icosphere": (_st, [c_int, c_double, POINTER(Allocator), POINTER(MeshStruct)]),
    "fbf_mesh_torus": (_st, [c_double, c_double, c_int, c_int, POINTER(Allocator), POINTER(MeshStruct)]),
    "fbf_mesh_dome": (_st, [c_int, c_int, c_double, c_double, POINTER(Allocator), POINTER(MeshStruct)]),
    "fbf_mesh_check": (_st, [POINTER(MeshStruct), c_double, POINTER(MeshReportStruct)]),
    "fbf_mesh_repair": (_st, [POINTER(MeshStruct), c_double, POINTER(Allocator), POINTER(MeshStruct),
                              POINTER(MeshReportStruct)]),
    "fbf_mesh_quality_sized": (_st, [POINTER(MeshStruct), POINTER(MeshQualityStruct), c_size_t]),
    "fbf_solver_name": (c_char_p, [c_enum]),
    "fbf_solver_available": (c_int, [c_enum]),
    "fbf_young_exponential": (c_double, [c_double, c_double, c_void_p]),
    "fbf_body_def_init": (_st, [POINTER(BodyDef), c_size_t, c_int]),
    "fbf_body_create": (_st, [POINTER(BodyDef), POINTER(_body_p)]),
    "fbf_body_create_ex": (_st, [POINTER(BodyDef), POINTER(_body_p), c_char_p, c_size_t]),
    "fbf_body_destroy": (None, [_body_p]),
    "fbf_body_fix": (_st, [_body_p, c_int, c_uint]),
    "fbf_body_set_acceleration": (_st, [_body_p, _dp]),
    "fbf_body_set_force": (_st, [_body_p, c_int, _dp]),
    "fbf_body_set_displacement": (_st, [_body_p, c_int, _dp]),
    "fbf_body_set_volume": (_st, [_body_p, c_double]),
    "fbf_body_get_rest_volume": (c_double, [_body_p]),
    "fbf_body_set_young": (_st, [_body_p, _dp]),
    "fbf_body_set_surface_tension": (_st, [_body_p, c_double]),
    "fbf_body_set_density": (_st, [_body_p, c_double]),
    "fbf_body_set_forces": (_st, [_body_p, c_int, _ip, _dp]),
    "fbf_body_clear_forces": (_st, [_body_p]),
    "fbf_body_fix_many": (_st, [_body_p, c_int, _ip, c_uint]),
    "fbf_body_get_fixed_axes": (c_int, [_body_p, c_int]),
    "fbf_body_step": (_st, [_body_p, c_int]),
    "fbf_body_refactor": (_st, [_body_p]),
    "fbf_body_clone": (_st, [_body_p, POINTER(_body_p)]),
    "fbf_body_reset": (_st, [_body_p]),
    "fbf_body_get_vertex_count": (c_int, [_body_p]),
    "fbf_body_get_fiber_count": (c_longlong, [_body_p]),
    "fbf_body_get_state_hash": (c_uint64, [_body_p]),
    "fbf_body_get_positions": (_st, [_body_p, _dp]),
    "fbf_body_get_positions_f": (_st, [_body_p, POINTER(c_float)]),
    "fbf_body_get_rest_positions": (_st, [_body_p, _dp]),
    "fbf_body_get_displacements": (_st, [_body_p, _dp]),
    "fbf_body_get_vertex_areas": (_st, [_body_p, _dp]),
    # issue 23 (engine input and normals)
    "fbf_body_create_from_float": (_st, [POINTER(BodyDef), c_void_p, c_size_t, c_void_p, c_size_t,
                                         POINTER(_body_p), c_char_p, c_size_t]),
    "fbf_body_get_normals": (_st, [_body_p, _dp]),
    "fbf_body_get_normals_f": (_st, [_body_p, POINTER(c_float)]),
    "fbf_body_get_pressure": (c_double, [_body_p]),
    "fbf_body_get_volume": (c_double, [_body_p]),
    "fbf_body_get_last_error": (c_char_p, [_body_p]),
    "fbf_body_get_triangle_count": (c_int, [_body_p]),
    "fbf_body_get_triangles": (_st, [_body_p, _ip]),
    "fbf_body_get_fixed": (_st, [_body_p, _up]),
    "fbf_body_to_mesh": (_st, [_body_p, POINTER(Allocator), POINTER(MeshStruct)]),
    "fbf_body_get_timings_sized": (_st, [_body_p, POINTER(Timings), c_size_t]),
    "fbf_body_get_stats_sized": (_st, [_body_p, POINTER(StepStatsStruct), c_size_t]),
    "fbf_tool_def_init": (_st, [POINTER(ToolDef), c_size_t, c_int]),
    "fbf_body_add_tool": (_st, [_body_p, POINTER(ToolDef), _ip]),
    "fbf_body_set_tool_pose": (_st, [_body_p, c_int, _dp, _dp]),
    "fbf_body_remove_tool": (_st, [_body_p, c_int]),
    "fbf_body_get_tool_contact": (_st, [_body_p, c_int, POINTER(ToolContactStruct)]),
    "fbf_body_get_contact_forces": (_st, [_body_p, _dp]),
    "fbf_body_get_tool_pose": (_st, [_body_p, c_int, _dp, _dp]),
    "fbf_body_get_tool_force": (_st, [_body_p, c_int, _dp, _dp]),
    "fbf_body_haptic_begin": (_st, [_body_p, c_int, POINTER(c_void_p)]),
    "fbf_haptic_force": (_st, [c_void_p, _dp, _dp, _dp, _dp]),
    "fbf_haptic_sync": (_st, [c_void_p]),
    "fbf_haptic_end": (None, [c_void_p]),
    "fbf_haptic_get_info": (_st, [c_void_p, POINTER(HapticInfoStruct)]),
    "fbf_body_get_reactions": (_st, [_body_p, _dp]),
    "fbf_body_grab": (_st, [_body_p, _dp, c_double, _ip]),
    "fbf_body_grab_ex": (_st, [_body_p, _dp, c_double, c_enum, _ip]),
    "fbf_body_move_grab": (_st, [_body_p, c_int, _dp]),
    "fbf_body_release_grab": (_st, [_body_p, c_int]),
    "fbf_body_get_grab_force": (_st, [_body_p, c_int, _dp]),
    "fbf_body_get_grab_vertices": (_st, [_body_p, c_int, c_int, _ip, _dp, _ip]),
    # Since 0.8.0 (issue 23: the command line's selection words).
    "fbf_select_vertices": (_st, [c_char_p, c_int, _dp, c_int, POINTER(ctypes.c_ubyte), _ip,
                                  POINTER(c_uint), c_char_p, c_size_t]),
}

# The old names of renamed functions (include/fiberfluid.h, "Old names (aliases, kept until
# 1.0)"): old name -> the name the package calls, which has the same prototype. The package
# does not call the old names; a library built before the rename has only them, and they are
# bound under the new names then (see Library.__init__).
ALIASES = {
    "fbf_body_vertex_count": "fbf_body_get_vertex_count",
    "fbf_body_triangle_count": "fbf_body_get_triangle_count",
    "fbf_body_fiber_count": "fbf_body_get_fiber_count",
    "fbf_body_state_hash": "fbf_body_get_state_hash",
    "fbf_body_pressure": "fbf_body_get_pressure",
    "fbf_body_volume": "fbf_body_get_volume",
    "fbf_body_rest_volume": "fbf_body_get_rest_volume",
    "fbf_body_is_fixed": "fbf_body_get_fixed_axes",
    "fbf_body_last_error": "fbf_body_get_last_error",
}


class LibraryNotFoundError(ImportError):
    """No libfiberfluid shared library was found (see the message for where it was looked for)."""


class LibraryVersionError(ImportError):
    """The libfiberfluid found has a version this package does not support."""


class Library:
    """A loaded libfiberfluid: the ctypes functions with their prototypes, and where it came from."""

    def __init__(self, path: str, how: str) -> None:
        self.path = path
        self.how = how
        self.cdll = ctypes.CDLL(path)
        self.missing: List[str] = []
        old_names = {new: old for old, new in ALIASES.items()}
        for name, (restype, argtypes) in PROTOTYPES.items():
            try:
                fn = getattr(self.cdll, name)
            except AttributeError:
                fn = getattr(self.cdll, old_names.get(name, name), None)  # before the rename
                if fn is None:
                    self.missing.append(name)
                    continue
            fn.restype = restype
            fn.argtypes = argtypes
            setattr(self, name, fn)
        if "fbf_version" in self.missing:
            raise LibraryVersionError(f"{path} is not libfiberfluid: it has no fbf_version()")
        self.version_number = int(self.cdll.fbf_version())
        major, rest = divmod(self.version_number, 10000)
        minor, patch = divmod(rest, 100)
        self.version = (major, minor, patch)
        if "fbf_version_string" not in self.missing:
            self.version_string = self.fbf_version_string().decode()
        else:
            self.version_string = f"{major}.{minor}.{patch}"
        # Same soname rule as the C ABI: while the major version is 0, major.minor must match
        # (a minor version may break binary compatibility); a later patch is compatible.
        if (major, minor) != (HEADER_MAJOR, HEADER_MINOR) or patch < HEADER_PATCH:
            raise LibraryVersionError(
                f"{path} ({how}) is libfiberfluid {self.version_string}; this fiberfluid "
                f"package wraps the {HEADER_VERSION_STRING} API and needs "
                f"{HEADER_MAJOR}.{HEADER_MINOR}.x with x >= {HEADER_PATCH}. Set "
                "FIBERFLUID_LIBRARY to a matching libfiberfluid.so or reinstall the package "
                "from a checkout of the matching version."
            )
        if self.version_string != f"{major}.{minor}.{patch}":
            raise LibraryVersionError(
                f"{path}: fbf_version_string() is {self.version_string!r} but fbf_version() is "
                f"{self.version_number}"
            )

    def has(self, name: str) -> bool:
        """Whether the library exports the function ``name``."""
        return hasattr(self, name)

    def __getattr__(self, name: str) -> Any:
        # Only reached for functions the library does not export.
        if name.startswith("fbf_"):
            raise NotImplementedError(
                f"{self.path} (libfiberfluid {self.version_string}) does not export {name}(), "
                "which this package needs for that call: rebuild the library"
            )
        raise AttributeError(name)


_lock = threading.Lock()
_library: Optional[Library] = None


def _checkout_build() -> Optional[Path]:
    """The checkout's build folder when the package runs from ``<checkout>/python/src`` (an
    editable install or PYTHONPATH) and ``make lib`` has built the library there, else None."""
    src = Path(__file__).resolve().parent.parent
    checkout = src.parent.parent
    if src.name != "src" or not (checkout / "include" / "fiberfluid.h").is_file():
        return None
    build = checkout / os.environ.get("FIBERFLUID_BUILD", "build")
    return build if (build / "libfiberfluid.so").exists() else None


def _candidates() -> List[tuple]:
    """(path or name, how it was found) in the order they are tried."""
    out = []
    env = os.environ.get("FIBERFLUID_LIBRARY")
    if env:
        out.append((env, "FIBERFLUID_LIBRARY"))
        return out  # an explicit choice is not second-guessed
    here = Path(__file__).resolve().parent
    for name in ("libfiberfluid.so", "libfiberfluid.dylib", "fiberfluid.dll"):
        p = here / name
        if p.exists():
            out.append((str(p), "the copy inside the fiberfluid package"))
    checkout = _checkout_build()
    if checkout is not None:
        out.append((str(checkout / "libfiberfluid.so"), "the checkout's build (editable install)"))
    found = ctypes.util.find_library("fiberfluid")
    if found:
        out.append((found, 'ctypes.util.find_library("fiberfluid")'))
    return out


def load(path: Optional[str] = None) -> Library:
    """The library, loaded on first use (or from ``path``, which replaces any loaded one)."""
    global _library
    with _lock:
        if path is not None:
            _library = Library(str(path), "fiberfluid.load_library(path)")
            return _library
        if _library is not None:
            return _library
        tried = []
        for cand, how in _candidates():
            if how == "FIBERFLUID_LIBRARY" and not Path(cand).exists():
                raise LibraryNotFoundError(
                    f"FIBERFLUID_LIBRARY is {cand!r}, which does not exist"
                )
            try:
                _library = Library(cand, how)
                return _library
            except OSError as e:  # cannot be loaded (wrong architecture, missing dependency)
                if how == "FIBERFLUID_LIBRARY":
                    raise LibraryNotFoundError(f"cannot load FIBERFLUID_LIBRARY={cand!r}: {e}") from e
                tried.append(f"{cand} ({how}): {e}")
        detail = ("; tried " + "; ".join(tried)) if tried else ""
        raise LibraryNotFoundError(
            "libfiberfluid not found: set FIBERFLUID_LIBRARY to the path of libfiberfluid.so, "
            "install the package from a fiberfluid checkout (pip install ./python builds and "
            "bundles the library), or install the library where the dynamic linker finds it "
            f"(make install PREFIX=/usr/local; ldconfig){detail}"
        )


def new_body_def(lib: Library) -> BodyDef:
    """A BodyDef with the library's defaults and this mirror's size and header version."""
    d = BodyDef()
    st = lib.fbf_body_def_init(ctypes.byref(d), ctypes.sizeof(BodyDef), HEADER_VERSION_NUMBER)
    if st != 0:
        raise LibraryVersionError(
            f"fbf_body_def_init refused the package's fbf_body_def ({ctypes.sizeof(BodyDef)} "
            f"bytes, header {HEADER_VERSION_STRING}): library {lib.version_string} is older"
        )
    return d


def new_tool_def(lib: Library) -> ToolDef:
    """A ToolDef with the library's defaults."""
    d = ToolDef()
    st = lib.fbf_tool_def_init(ctypes.byref(d), ctypes.sizeof(ToolDef), HEADER_VERSION_NUMBER)
    if st != 0:
        raise LibraryVersionError(
            f"fbf_tool_def_init refused the package's fbf_tool_def ({ctypes.sizeof(ToolDef)} bytes)"
        )
    return d
