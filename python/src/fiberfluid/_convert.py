"""numpy conversions at the boundary: what the C API takes, or a clear TypeError / ValueError."""

from __future__ import annotations

import ctypes
import numbers
from typing import Any, Tuple

import numpy as np

INT_MIN, INT_MAX = -(2**31), 2**31 - 1
SIZE_MAX = 2 ** (8 * ctypes.sizeof(ctypes.c_size_t)) - 1


def _as_array(value: Any, what: str) -> np.ndarray:
    try:
        arr = np.asarray(value)
    except Exception as e:  # ragged lists and the like
        raise ValueError(f"{what}: cannot be read as an array ({e})") from None
    if arr.dtype == object:
        raise TypeError(f"{what} must be numbers, got an array of Python objects")
    return arr


def real_array(value: Any, what: str, shape: Tuple[int, ...] = (-1, 3)) -> np.ndarray:
    """``value`` as a C-contiguous float64 array of ``shape`` (-1: any length).

    Integers and floats of any width are converted; booleans, complex numbers, strings and
    objects are refused (TypeError), a wrong shape is refused (ValueError).
    """
    arr = _as_array(value, what)
    if arr.dtype.kind not in "iuf":
        raise TypeError(
            f"{what} must be real numbers (int or float), got dtype {arr.dtype}"
            + (" (booleans are not coordinates)" if arr.dtype.kind == "b" else "")
        )
    check_shape(arr, shape, what)
    return np.ascontiguousarray(arr, dtype=np.float64)


# The field names of a structured vertex buffer's positions, most likely first.
_POSITION_FIELDS = ("pos", "position", "positions", "xyz", "p", "vertex", "vertices", "co")


def structured_xyz(value: Any) -> Any:
    """A structured (record) vertex array as the N×3 view of its coordinates, without a copy
    where numpy can: its fields ``x, y, z``, else its field of three numbers named ``pos``,
    ``position``, ``xyz``... or its only one. Anything not structured is returned unchanged; a
    structured array with none of these raises TypeError (pass its coordinates: ``buf["pos"]``)."""
    if not isinstance(value, np.ndarray) or value.dtype.names is None:
        return value
    names = value.dtype.names
    fields = value.dtype.fields or {}
    if value.ndim == 1 and all(n in names and fields[n][0].kind in "iuf" and fields[n][0].shape == ()
                               for n in "xyz"):
        from numpy.lib import recfunctions

        return recfunctions.structured_to_unstructured(value[["x", "y", "z"]])
    triples = [n for n in names if fields[n][0].shape == (3,) and fields[n][0].base.kind in "iuf"]
    named = [n for n in _POSITION_FIELDS if n in triples]
    if value.ndim == 1 and (named or len(triples) == 1):
        return value[(named or triples)[0]]
    raise TypeError(f"positions: a structured array of fields {list(names)} has no coordinates "
                    "(fields x, y, z or one field of 3 numbers such as 'pos'): pass them, "
                    "e.g. buffer['pos']")


def check_shape(arr: np.ndarray, shape: Tuple[int, ...], what: str) -> None:
    """ValueError unless ``arr.shape`` matches ``shape`` (-1 matches any length)."""
    ok = arr.ndim == len(shape) and all(s == -1 or s == a for s, a in zip(shape, arr.shape))
    if not ok:
        want = "(" + ", ".join("N" if s == -1 else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        raise ValueError(f"{what} must have shape {want}, got shape {arr.shape}")


def int_array(value: Any, what: str, shape: Tuple[int, ...] = (-1,)) -> np.ndarray:
    """``value`` as a C-contiguous C-int (int32) array of ``shape``.

    Any integer dtype is converted (values must fit a C int); floats are accepted only when every
    value is a whole number (ValueError otherwise); booleans, strings and objects are refused
    (TypeError).
    """
    arr = _as_array(value, what)
    kind = arr.dtype.kind
    if kind == "f":
        if arr.size and not (np.all(np.isfinite(arr)) and np.all(arr == np.round(arr))):
            raise ValueError(f"{what} must be whole numbers, got floats with a fractional part")
    elif kind not in "iu":
        raise TypeError(f"{what} must be integers, got dtype {arr.dtype}")
    check_shape(arr, shape, what)
    if arr.size and (arr.min() < INT_MIN or arr.max() > INT_MAX):
        raise ValueError(f"{what}: values must fit a C int (|v| < 2**31)")
    return np.ascontiguousarray(arr, dtype=np.intc)


def vertex_indices(value: Any, vertex_count: int, what: str = "vertices") -> np.ndarray:
    """One index, an array of indices, or a boolean mask of length N, as int32 indices.

    Ranges are left to the library (it names the bad entry), negative indices are not wrapped.
    """
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{what} must be a vertex index, an array of them or a boolean mask")
    if isinstance(value, numbers.Integral):
        return np.array([integer(value, what)], dtype=np.intc)
    arr = _as_array(value, what)
    if arr.dtype.kind == "b":
        if arr.shape != (vertex_count,):
            raise ValueError(
                f"{what}: a boolean mask must have one entry per vertex ({vertex_count}), "
                f"got shape {arr.shape}"
            )
        return np.flatnonzero(arr).astype(np.intc)
    return int_array(arr.reshape(-1) if arr.ndim == 0 else arr, what, (-1,))


def vec3(value: Any, what: str) -> np.ndarray:
    """A 3-vector as a float64 array."""
    return real_array(value, what, (3,))


def real(value: Any, what: str) -> float:
    """A real number (int or float, not bool) as a Python float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise TypeError(f"{what} must be a real number, not {type(value).__name__}")
    return float(value)


def integer(value: Any, what: str, lo: int = INT_MIN, hi: int = INT_MAX) -> int:
    """An integer (not bool, not float) as a Python int that fits [lo, hi] (default: a C int).

    ctypes would cut a larger one to its low bits without a word (2**32 + 5 would be 5), so it
    raises OverflowError instead.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{what} must be an integer, not {type(value).__name__}")
    n = int(value)
    if not lo <= n <= hi:
        raise OverflowError(f"{what} = {n} does not fit its C type ({lo} .. {hi})")
    return n


def dptr(arr: np.ndarray) -> "ctypes._Pointer[ctypes.c_double]":
    """A ``double *`` into a C-contiguous float64 array (keep the array alive)."""
    return arr.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def iptr(arr: np.ndarray) -> "ctypes._Pointer[ctypes.c_int]":
    """An ``int *`` into a C-contiguous int32 array (keep the array alive)."""
    return arr.ctypes.data_as(ctypes.POINTER(ctypes.c_int))
