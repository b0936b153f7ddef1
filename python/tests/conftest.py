"""Shared fixtures: the checkout, the test meshes, a C compiler and the C reference driver."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path
from typing import Dict

import numpy as np
import pytest

import fiberfluid

HERE = Path(__file__).resolve().parent
REPO = Path(os.environ.get("FIBERFLUID_REPO", HERE.parent.parent))
INCLUDE = REPO / "include"
MESHES = Path(os.environ.get("FBF_MESHES", REPO.parent / "shared" / "meshes"))


def loaded_library_file() -> Path:
    """The file of the libfiberfluid this process loaded (whatever way the package found it)."""
    fiberfluid.load_library()
    with open("/proc/self/maps") as f:
        for line in f:
            if "libfiberfluid" in line:
                return Path(line.split()[-1])
    return Path(fiberfluid.library_path())  # pragma: no cover - not Linux


@pytest.fixture(scope="session")
def meshes() -> Path:
    """The folder of the public test meshes (skips when absent)."""
    if not (MESHES / "liver2.obj").is_file():
        pytest.skip(f"test meshes not found in {MESHES} (set FBF_MESHES)")
    return MESHES


@pytest.fixture(scope="session")
def cc() -> str:
    """A C compiler and the header (skips when either is missing)."""
    compiler = os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
    if not compiler or not shutil.which(compiler):
        pytest.skip("no C compiler")
    if not (INCLUDE / "fiberfluid.h").is_file():
        pytest.skip(f"no {INCLUDE}/fiberfluid.h (set FIBERFLUID_REPO to the checkout)")
    return compiler


@pytest.fixture(scope="session")
def libdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder where the loaded library is also found under its soname (for linking C)."""
    lib = loaded_library_file()
    d = tmp_path_factory.mktemp("lib")
    major, minor, _ = (int(x) for x in fiberfluid.library_version().split("."))
    soname = f"libfiberfluid.so.{major}.{minor}" if major == 0 else f"libfiberfluid.so.{major}"
    for name in ("libfiberfluid.so", soname):
        (d / name).symlink_to(lib)
    return d


def compile_c(cc: str, source: Path, out: Path, libdir: Path = None) -> Path:
    """Compiles ``source`` against include/ (and the library when ``libdir`` is given)."""
    cmd = [cc, "-std=c99", "-O2", "-Wall", "-Wextra", f"-I{INCLUDE}", str(source), "-o", str(out)]
    if libdir is not None:
        cmd += [f"-L{libdir}", f"-Wl,-rpath,{libdir}", "-lfiberfluid"]
    cmd += ["-lm"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        pytest.fail(f"{' '.join(cmd)} failed:\n{r.stderr}")
    return out


@pytest.fixture(scope="session")
def ref_driver(cc: str, libdir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """tests/ref_driver.c built against the library the package loaded."""
    return compile_c(cc, HERE / "ref_driver.c", tmp_path_factory.mktemp("driver") / "ref_driver", libdir)


@pytest.fixture(scope="session")
def run_case(ref_driver: Path, libdir: Path):
    """run_case(name) -> {quantity: array} printed by the C driver (parsed exactly)."""
    cache: Dict[str, Dict[str, np.ndarray]] = {}

    def run(name: str) -> Dict[str, np.ndarray]:
        if name not in cache:
            env = dict(os.environ, LD_LIBRARY_PATH=str(libdir))
            r = subprocess.run([str(ref_driver), name, str(MESHES)], capture_output=True,
                               text=True, env=env)
            if r.returncode != 0:
                pytest.fail(f"ref_driver {name} failed:\n{r.stderr}")
            out: Dict[str, np.ndarray] = {}
            for line in r.stdout.splitlines():
                key, n, *vals = line.split()
                assert len(vals) == int(n), line
                if key.endswith("state_hash"):
                    out[key] = np.array([int(v) for v in vals], dtype=np.uint64)
                else:
                    out[key] = np.array([float(v) for v in vals])  # %.17g reads back exactly
            cache[name] = out
        return cache[name]

    return run
