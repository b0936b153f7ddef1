"""What an installation finds: the checkout's build from python/src, the `fiberfluid` command."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO

SRC = REPO / "python" / "src"


def run_from_src(code: str, **env: str) -> subprocess.CompletedProcess:
    """``code`` in a Python that imports the package from the checkout's python/src."""
    e = {k: v for k, v in os.environ.items() if k not in ("FIBERFLUID_LIBRARY", "FIBERFLUID_BUILD")}
    e.update(env, PYTHONPATH=str(SRC))
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=e,
                          cwd="/")


@pytest.fixture
def checkout_build() -> Path:
    build = REPO / "build"
    if not (build / "libfiberfluid.so").exists() or not (SRC / "fiberfluid").is_dir():
        pytest.skip(f"no {build}/libfiberfluid.so or {SRC} (set FIBERFLUID_REPO)")
    return build


def test_package_in_a_checkout_finds_the_checkout_build(checkout_build):
    r = run_from_src("import fiberfluid as ff; print(ff.__file__); print(ff.library_path())")
    assert r.returncode == 0, r.stderr
    where, lib = r.stdout.split()
    assert Path(where) == SRC / "fiberfluid" / "__init__.py"
    assert Path(lib) == checkout_build / "libfiberfluid.so"


def test_fiberfluid_build_chooses_the_folder(checkout_build, tmp_path):
    # A FIBERFLUID_BUILD folder without a library: not a candidate; the error lists what was tried.
    r = run_from_src("import fiberfluid as ff\n"
                     "try:\n    print(ff.library_path())\n"
                     "except ImportError as e:\n    print('LNF', e)\n",
                     FIBERFLUID_BUILD="build/no-such-folder")
    assert r.returncode == 0, r.stderr
    assert str(checkout_build / "libfiberfluid.so") not in r.stdout


def test_command_runs_the_program(checkout_build):
    if not (checkout_build / "fiberfluid").is_file():
        pytest.skip("no build/fiberfluid (make)")
    r = run_from_src("import sys; from fiberfluid._cli import main; sys.exit(main(['--version']))")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().startswith("fiberfluid ")


def test_command_without_program_says_so(tmp_path):
    # A copy of the package outside any checkout, with no bin/: exit 127 and a message.
    pkg = tmp_path / "fiberfluid"
    pkg.mkdir()
    for f in (SRC / "fiberfluid").glob("*.py"):
        (pkg / f.name).write_text(f.read_text())
    e = {k: v for k, v in os.environ.items() if k != "FIBERFLUID_LIBRARY"}
    e["PYTHONPATH"] = str(tmp_path)
    r = subprocess.run([sys.executable, "-c", "import sys; from fiberfluid._cli import main; "
                        "sys.exit(main(['--version']))"], capture_output=True, text=True, env=e)
    assert r.returncode == 127 and "not in this installation" in r.stderr, r.stdout + r.stderr
