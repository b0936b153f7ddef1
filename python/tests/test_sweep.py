"""fiberfluid.sweep: a sweep through a process pool, a multiprocessing Pool and a Dask LocalCluster
gives, point for point and bit for bit, what a serial run of the same points gives."""

from __future__ import annotations

import ctypes
import ctypes.util
import multiprocessing
import os
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import fiberfluid as ff
from fiberfluid import sweep

POINTS = sweep.grid(young=[2.0, 5.0], gamma=[1.0, 3.0], subdivisions=[2])


def hang(young: float, gamma: float, subdivisions: int = 1) -> dict:
    """A sweep point: an icosphere hung by its cap under gravity, its summary with positions."""
    mesh = ff.Mesh.icosphere(subdivisions, 1.0)
    with ff.Body(mesh, young=young, surface_tension=gamma, density=1.0) as body:
        body.fix(mesh.positions[:, 2] >= 0.8)
        body.set_acceleration([0, 0, -10])
        body.step(4)
        out = sweep.summary(body, positions=True)
    out["pid"] = os.getpid()
    return out


def press(young: float) -> dict:
    """A sweep point with a tool: a plane pushed up into a sphere fixed at its top."""
    mesh = ff.Mesh.icosphere(1, 1.0)
    with ff.Body(mesh, young=young, surface_tension=1.0, density=1.0) as body:
        body.fix(mesh.positions[:, 2] >= 0.8)
        plane = body.add_tool("plane", position=[0, 0, -1.01])
        plane.set_pose([0, 0, -0.8])
        body.step(3)
        return sweep.summary(body)


def blas_threads(_: object) -> int:
    """The thread count of the OpenBLAS that libfiberfluid loaded, in this worker."""
    ff.Mesh.icosphere(0)  # loads libfiberfluid, and with it BLAS
    blas = ctypes.CDLL("libopenblas.so.0")  # the copy already loaded (same soname)
    return int(blas.openblas_get_num_threads())


def need(module: str):
    """pytest.importorskip, or with FBF_SWEEP_STRICT=1 (CI) a plain import: an error, not a skip."""
    if os.environ.get("FBF_SWEEP_STRICT") == "1":
        return __import__(module)
    return pytest.importorskip(module)


def mark(i: int, folder: str) -> None:
    """Fails at point 0; the others leave a file behind after a while."""
    import time

    if i == 0:
        raise ValueError("point 0")
    time.sleep(0.4)
    with open(os.path.join(folder, str(i)), "w"):
        pass


def crash(_: object) -> None:
    os._exit(3)


def assert_same(got: dict, want: dict) -> None:
    """Bit for bit: every number and array of the summaries equal (the pids aside)."""
    assert set(got) == set(want)
    for key in want:
        if key == "pid":
            continue
        a, b = np.asarray(got[key]), np.asarray(want[key])
        assert a.shape == b.shape and a.dtype == b.dtype, key
        assert a.tobytes() == b.tobytes(), key


@pytest.fixture(scope="module")
def serial():
    return [hang(**p) for p in POINTS]


def test_import_is_lazy():
    """import fiberfluid (and fiberfluid.sweep) loads no C library: a worker pins BLAS first."""
    if not os.path.exists("/proc/self/maps"):
        pytest.skip("needs /proc/self/maps")
    code = ("import fiberfluid, fiberfluid.sweep\n"
            "maps = open('/proc/self/maps').read()\n"
            "assert 'libfiberfluid' not in maps and 'libopenblas.so' not in maps, 'loaded'\n"
            "fiberfluid.Mesh.icosphere(0)\n"
            "assert 'libfiberfluid' in open('/proc/self/maps').read()\n")
    env = {k: v for k, v in os.environ.items() if k != "FIBERFLUID_LIBRARY"}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr


def test_grid_order():
    assert sweep.grid(a=[1, 2], b="xy") == [
        {"a": 1, "b": "x"}, {"a": 1, "b": "y"}, {"a": 2, "b": "x"}, {"a": 2, "b": "y"}]
    assert sweep.grid() == [{}]


def test_points_differ(serial):
    """The points give different results (else the order checks below could not fail)."""
    hashes = [r["state_hash"] for r in serial]
    assert len(set(hashes)) == len(hashes)
    assert all(r["max_displacement"] > 0 and r["reaction"][2] != 0 for r in serial)


def test_process_pool_equals_serial(serial):
    with ProcessPoolExecutor(max_workers=2) as pool:
        got = sweep.run(hang, POINTS, pool)
    assert len(got) == len(POINTS)
    for g, s in zip(got, serial):
        assert_same(g, s)
    assert os.getpid() not in {g["pid"] for g in got}


def test_own_pool_equals_serial(serial):
    got = sweep.run(hang, POINTS, workers=2)
    for g, s in zip(got, serial):
        assert_same(g, s)
    assert len({g["pid"] for g in got}) <= 2 and os.getpid() not in {g["pid"] for g in got}


def test_in_process(serial):
    got = sweep.run(hang, POINTS, workers=0)
    for g, s in zip(got, serial):
        assert_same(g, s)
    assert {g["pid"] for g in got} == {os.getpid()}


def test_multiprocessing_pool(serial):
    """apply_async, as in multiprocessing.Pool and ray.util.multiprocessing.Pool."""
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        got = sweep.run(hang, POINTS, pool)
    for g, s in zip(got, serial):
        assert_same(g, s)


def test_tool_summary():
    got = sweep.run(press, [1.0, 4.0], workers=0)
    for r in got:
        assert r["tool_forces"].shape == (1, 3) and r["contact_areas"].shape == (1,)
        assert r["tool_forces"][0, 2] < 0 and r["contact_areas"][0] > 0  # the body pushes down
    assert got[0]["tool_forces"][0, 2] != got[1]["tool_forces"][0, 2]


def test_failure_is_an_entry():
    points = [dict(young=2.0, gamma=1.0), dict(young=-1.0, gamma=1.0), dict(young=5.0, gamma=1.0)]
    with ProcessPoolExecutor(max_workers=2) as pool:
        got = sweep.run(hang, points, pool)
    assert isinstance(got[1], sweep.Failure) and not isinstance(got[0], sweep.Failure)
    f = got[1]
    assert f.params == points[1] and f.status == "INVALID_ARGUMENT"
    assert f.type == "fiberfluid.InvalidArgumentError" and "young" in f.message.lower()
    assert "hang" in f.traceback
    assert_same(got[2], hang(**points[2]))


def test_failure_raises():
    points = [dict(young=2.0, gamma=1.0), dict(young=-1.0, gamma=1.0)]
    with ProcessPoolExecutor(max_workers=2) as pool:
        with pytest.raises(ff.InvalidArgumentError):
            sweep.run(hang, points, pool, errors="raise")
    with pytest.raises(ff.InvalidArgumentError):
        sweep.run(hang, points, workers=0, errors="raise")
    with pytest.raises(ValueError):
        sweep.run(hang, points, workers=0, errors="ignore")


def test_raise_cancels_the_rest(tmp_path):
    points = [dict(i=i, folder=str(tmp_path)) for i in range(8)]
    with ProcessPoolExecutor(max_workers=1) as pool:
        with pytest.raises(ValueError, match="point 0"):
            sweep.run(mark, points, pool, errors="raise")
    assert len(list(tmp_path.iterdir())) < 4  # the queued ones ran, not the cancelled ones
    got = sweep.run(mark, points, workers=2)  # the contrast: errors="return" runs them all
    assert isinstance(got[0], sweep.Failure) and got[1:] == [None] * 7
    assert len(list(tmp_path.iterdir())) == 7


def test_dead_worker_is_a_failure():
    got = sweep.run(crash, [0], workers=1)
    assert isinstance(got[0], sweep.Failure) and "BrokenProcessPool" in got[0].type


def test_not_an_executor():
    with pytest.raises(TypeError, match="submit"):
        sweep.run(hang, POINTS, executor=object())


def test_not_importable():
    """A lambda, or a function of a notebook, cannot reach a spawned worker: said before any
    worker starts (not as a failure of every point)."""
    with pytest.raises(TypeError, match="top level"):
        sweep.run(lambda young: young, [1.0], workers=1)
    code = ("from fiberfluid import sweep\n"
            "def f(x): return x\n"
            "try:\n"
            "    sweep.run(f, [1], workers=1)\n"
            "except TypeError as e:\n"
            "    assert 'interactive' in str(e), e\n"
            "else:\n"
            "    raise SystemExit('no error')\n")
    r = subprocess.run([sys.executable, "-"], input=code, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr + r.stdout
    assert sweep.run(lambda young: 2 * young, [1.0, 2.0], workers=0) == [2.0, 4.0]


def _openblas_loaded_by_library() -> bool:
    """Whether the thread tests can tell 1 thread from several: libfiberfluid brings OpenBLAS,
    2+ cores, and no variable OpenBLAS reads already set."""
    if not os.path.exists("/proc/self/maps") or not hasattr(os, "sched_getaffinity"):
        return False
    ff.Mesh.icosphere(0)
    with open("/proc/self/maps") as f:
        loaded = "libopenblas" in f.read()
    preset = {"OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS"} & set(os.environ)
    return loaded and len(os.sched_getaffinity(0)) >= 2 and not preset


def test_blas_pinned_in_workers():
    if not _openblas_loaded_by_library():
        pytest.skip("needs Linux, OpenBLAS, 2+ cores and no *_NUM_THREADS in the environment")
    assert sweep.run(blas_threads, [0, 1], workers=2) == [1, 1]
    # the contrast (this test can fail): unpinned, a fresh worker's OpenBLAS takes every core
    assert sweep.run(blas_threads, [0], workers=1, threads=None)[0] > 1


def test_blas_pinned_in_forked_workers():
    """A forked worker inherits the parent's loaded BLAS: threadpoolctl limits it."""
    need("threadpoolctl")
    if not _openblas_loaded_by_library():
        pytest.skip("needs Linux, OpenBLAS, 2+ cores and no *_NUM_THREADS in the environment")
    ff.Mesh.icosphere(0)  # the parent loads the library before forking
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("fork")) as pool:
        assert sweep.run(blas_threads, [0, 1], pool) == [1, 1]


def test_dask_local_cluster(serial):
    distributed = need("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        got = sweep.run(hang, POINTS, client)  # the Client: submit(pure=False)
        points = POINTS + [dict(young=-1.0, gamma=1.0)]
        got_executor = sweep.run(hang, points, client.get_executor())
    for g, e, s in zip(got, got_executor, serial):
        assert_same(g, s)
        assert_same(e, s)
    assert os.getpid() not in {g["pid"] for g in got}
    assert isinstance(got_executor[-1], sweep.Failure)
    assert got_executor[-1].status == "INVALID_ARGUMENT"
