"""fiberfluid.sweep: a parameter sweep of independent bodies on many cores and machines.

A sweep point is a plain function of plain parameters that builds its own Body in the worker and
returns a summary (numbers, strings, numpy arrays, dicts of them): a Body, a Tool or a Haptic holds
a C handle and never crosses processes. ::

    import fiberfluid as ff
    from fiberfluid import sweep

    def hang(young, gamma):                 # at module level: workers import it by name
        mesh = ff.Mesh.icosphere(2, 1.0)    # or ff.Mesh.load(path): the path crosses, not the mesh
        with ff.Body(mesh, young=young, surface_tension=gamma, density=1.0) as body:
            body.fix(mesh.positions[:, 2] >= 0.8)
            body.set_acceleration([0, 0, -10])
            body.step(10)
            return sweep.summary(body)

    if __name__ == "__main__":
        points = sweep.grid(young=[3.0, 9.0, 27.0], gamma=[1.0, 3.0])
        results = sweep.run(hang, points, workers=2)       # in the order of points
        bad = [r for r in results if isinstance(r, sweep.Failure)]

:func:`run` takes any executor: ``None`` (a process pool it makes and shuts down),
``concurrent.futures`` executors (``ProcessPoolExecutor``, ``mpi4py.futures``, Dask's
``client.get_executor()``), a Dask ``distributed.Client`` itself, or a pool with ``apply_async``
(``multiprocessing.Pool``, Ray's ``ray.util.multiprocessing.Pool``). In each worker, before the
point's function runs, :func:`pin_threads` sets ``OPENBLAS_NUM_THREADS``, ``OMP_NUM_THREADS``
and ``MKL_NUM_THREADS`` (read by BLAS when libfiberfluid loads it: ``import fiberfluid`` does not
load the C library, the first Mesh or Body does) and, when threadpoolctl is installed, limits the
BLAS already loaded (a forked worker inherits its parent's). One body per core, one thread per
body: a sweep gains by running bodies side by side, not by splitting one body's BLAS calls.
"""

from __future__ import annotations

import contextlib
import itertools
import multiprocessing
import os
import pickle
import sys
import traceback
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import (TYPE_CHECKING, Any, Callable, ContextManager, Dict, Iterable, List,
                    Mapping, Optional)

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from ._body import Body

__all__ = ["Failure", "grid", "pin_threads", "run", "summary"]

_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@dataclass(frozen=True)
class Failure:
    """The entry of a point whose function raised (with ``errors="return"``): plain data, so that
    it crosses processes whatever the exception was."""

    params: Any  #: the point, as given
    type: str  #: the exception's class, e.g. "fiberfluid.DivergedError" or "ValueError"
    message: str  #: str() of the exception
    status: Optional[str]  #: the Status name of a fiberfluid.Error (e.g. "DIVERGED"), else None
    traceback: str  #: the formatted traceback, from the worker

    def __str__(self) -> str:
        return f"{self.type}: {self.message} (point {self.params!r})"


def grid(**axes: Iterable[Any]) -> List[Dict[str, Any]]:
    """The Cartesian product of the axes as a list of keyword dicts, the last axis varying fastest:
    ``grid(young=[1, 2], gamma=[0, 5])`` is ``[{"young": 1, "gamma": 0}, {"young": 1, "gamma": 5},
    {"young": 2, "gamma": 0}, {"young": 2, "gamma": 5}]``."""
    names = list(axes)
    values = itertools.product(*(list(axes[n]) for n in names))
    return [dict(zip(names, v)) for v in values]


def pin_threads(threads: int = 1) -> None:
    """Limits BLAS and OpenMP to ``threads`` threads in this process: sets the environment
    variables BLAS reads when it loads (libfiberfluid loads it at the first Mesh or Body) and, when
    threadpoolctl is installed, limits the thread pools already loaded. Usable as a pool's
    ``initializer``; :func:`run` calls it in every worker."""
    for name in _THREAD_VARIABLES:
        os.environ[name] = str(int(threads))
    try:
        from threadpoolctl import threadpool_limits  # type: ignore[import-not-found]
    except ImportError:
        return
    threadpool_limits(int(threads))


class _Point:
    """The callable each worker runs (picklable: the function is sent by reference)."""

    def __init__(self, fn: Callable[..., Any], threads: Optional[int], catch: bool) -> None:
        self.fn, self.threads, self.catch = fn, threads, catch

    def __call__(self, params: Any) -> Any:
        if self.threads is not None:
            pin_threads(self.threads)
        if not self.catch:
            return _call(self.fn, params)
        try:
            return _call(self.fn, params)
        except Exception as e:  # a failed point is an entry, not the end of the sweep
            return _failure(params, e)


def _call(fn: Callable[..., Any], params: Any) -> Any:
    return fn(**params) if isinstance(params, Mapping) else fn(params)


def _failure(params: Any, e: BaseException) -> Failure:
    cls = type(e)
    module = "fiberfluid" if cls.__module__.startswith("fiberfluid.") else cls.__module__
    name = cls.__qualname__ if module == "builtins" else f"{module}.{cls.__qualname__}"
    status = getattr(getattr(e, "status", None), "name", None)
    tb = "".join(traceback.format_exception(cls, e, e.__traceback__))
    return Failure(params, name, str(e), status if isinstance(status, str) else None, tb)


def run(fn: Callable[..., Any], params: Iterable[Any], executor: Any = None, *,
        workers: Optional[int] = None, errors: str = "return",
        threads: Optional[int] = 1) -> List[Any]:
    """Runs ``fn`` on every point of ``params`` through ``executor`` and returns the results in the
    order of ``params``.

    A point that is a mapping is passed as keywords (``fn(**point)``), anything else as the one
    argument (``fn(point)``). ``fn`` must be importable by the workers (defined at a module's top
    level); the points and the results are pickled, so keep them plain.

    ``executor``: ``None`` makes a ``ProcessPoolExecutor`` of ``workers`` processes (default: the
    CPU count; started with "spawn", so that no worker inherits a loaded library or BLAS threads)
    and shuts it down; ``workers=0`` runs the points here, one after the other (for debugging;
    the environment of this process is left alone). Otherwise any object with ``submit(fn, x)``
    returning a future with ``result()`` (``concurrent.futures`` executors, Dask's ``Client`` and
    ``client.get_executor()``), or with ``apply_async(fn, (x,))`` (``multiprocessing.Pool``,
    ``ray.util.multiprocessing.Pool``); it is not shut down.

    ``errors="return"``: a point whose function raises gives a :class:`Failure` in its place and
    the other points go on; so does a point whose worker died or whose result could not be sent
    back. ``errors="raise"``: the first failure in the order of ``params`` is raised (as the
    executor delivers it) after cancelling the points not yet started.

    ``threads``: the BLAS/OpenMP threads of each worker (:func:`pin_threads`); ``None`` leaves
    them alone.
    """
    if errors not in ("return", "raise"):
        raise ValueError(f'errors must be "return" or "raise", not {errors!r}')
    points = list(params)
    catch = errors == "return"
    if executor is None and workers == 0:
        point = _Point(fn, None, catch)
        with _limits(threads):
            return [point(p) for p in points]
    point = _Point(fn, threads, catch)
    if executor is None:
        n = workers if workers is not None else (os.cpu_count() or 1)
        if n < 0:
            raise ValueError(f"workers must be >= 0, not {n}")
        _check_importable(fn)
        ctx = multiprocessing.get_context("spawn")
        n = max(1, min(n, len(points) or 1))
        with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
            return _collect(_submit(pool, point, points), points, catch)
    return _collect(_submit(executor, point, points), points, catch)


def _limits(threads: Optional[int]) -> ContextManager[Any]:
    """threadpoolctl's limits for the points run here (no environment variables: this process
    may have loaded BLAS long ago, and its environment is not the sweep's to change)."""
    if threads is None:
        return contextlib.nullcontext()
    try:
        from threadpoolctl import threadpool_limits  # type: ignore[import-not-found]
    except ImportError:
        return contextlib.nullcontext()
    return threadpool_limits(threads)


def _check_importable(fn: Callable[..., Any]) -> None:
    """A spawned worker gets ``fn`` by name: say so now rather than fail every point."""
    try:
        pickle.dumps(fn)
    except Exception as e:
        raise TypeError(f"{fn!r} cannot be sent to a worker process ({e}): define it at the top "
                        "level of a module") from None
    main = sys.modules.get("__main__")
    main_file = getattr(main, "__file__", None) or ""
    if getattr(fn, "__module__", None) == "__main__" and not os.path.isfile(main_file):
        raise TypeError(f"{fn!r} is defined in an interactive session (a notebook), which spawned "
                        "workers cannot import: put it in a .py module and import it, or pass a "
                        "Dask Client (it sends functions by value)")


def _submit(executor: Any, point: _Point, points: List[Any]) -> List[Any]:
    """One pending result per point, each with ``result()`` or ``get()``."""
    if hasattr(executor, "submit"):
        if hasattr(executor, "gather") and hasattr(executor, "scheduler"):  # a Dask Client
            # pure=False: two equal points are two tasks (a Dask Client would merge them)
            return [executor.submit(point, p, pure=False) for p in points]
        return [executor.submit(point, p) for p in points]
    if hasattr(executor, "apply_async"):
        return [executor.apply_async(point, (p,)) for p in points]
    raise TypeError(f"{type(executor).__name__} has neither submit() nor apply_async(): give a "
                    "concurrent.futures executor, a Dask Client or a multiprocessing-style Pool")


def _collect(pending: List[Any], points: List[Any], catch: bool) -> List[Any]:
    out: List[Any] = []
    try:
        for p, f in zip(points, pending):
            try:
                out.append(f.result() if hasattr(f, "result") else f.get())
            except Exception as e:  # raised by fn, or the worker died, or the result did not pickle
                if not catch:
                    raise
                out.append(_failure(p, e))
    except BaseException:  # a raise, or Ctrl-C here: the points not started are not started
        for g in pending[len(out):]:
            if hasattr(g, "cancel"):
                g.cancel()
        raise
    return out


def summary(body: "Body", positions: bool = False) -> Dict[str, Any]:
    """A plain summary of a Body after its steps, to return from a sweep point: ``pressure``,
    ``volume``, ``volume_ratio`` (V/V0), ``max_displacement`` (max |u|), ``reaction`` (the sum of
    the supports' reactions, 3), ``tool_forces`` (K×3: each tool's force from the body, in the
    order of ``body.tools``), ``contact_areas`` (K), ``state_hash``; and ``positions`` (N×3) when
    asked."""
    u = body.displacements
    tools = body.tools
    out: Dict[str, Any] = dict(
        pressure=body.pressure,
        volume=body.volume,
        volume_ratio=body.volume / body.rest_volume,
        max_displacement=float(np.sqrt((u * u).sum(axis=1)).max()) if len(u) else 0.0,
        reaction=body.reactions.sum(axis=0),
        tool_forces=np.array([t.contact.force for t in tools]).reshape(len(tools), 3),
        contact_areas=np.array([t.contact.area for t in tools], np.float64),
        state_hash=body.state_hash,
    )
    if positions:
        out["positions"] = body.positions
    return out
