"""Finding the library: FIBERFLUID_LIBRARY, the bundled copy, find_library; clear errors."""

from __future__ import annotations

import os
import subprocess
import sys

from conftest import loaded_library_file


def run_python(code: str, **env: str) -> subprocess.CompletedProcess:
    e = dict(os.environ)
    e.update(env)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=e)


def test_environment_variable_wins():
    lib = str(loaded_library_file())
    r = run_python("import fiberfluid as ff; print(ff.library_path()); print(ff.library_version())",
                   FIBERFLUID_LIBRARY=lib)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split()[0] == lib


def test_missing_library_is_a_clear_error(tmp_path):
    code = ("import fiberfluid as ff\n"
            "try:\n    ff.Mesh.icosphere(1)\n"
            "except ff.LibraryNotFoundError as e:\n    print('LNF', e)\n")
    r = run_python(code, FIBERFLUID_LIBRARY=str(tmp_path / "nope.so"))
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("LNF") and "FIBERFLUID_LIBRARY" in r.stdout


def test_not_a_library(tmp_path):
    bad = tmp_path / "libfiberfluid.so"
    bad.write_text("not an ELF file")
    code = ("import fiberfluid as ff\n"
            "try:\n    ff.load_library()\n"
            "except ImportError as e:\n    print(type(e).__name__, e)\n")
    r = run_python(code, FIBERFLUID_LIBRARY=str(bad))
    assert r.stdout.startswith("LibraryNotFoundError") and "cannot load" in r.stdout, r.stdout + r.stderr


def test_import_needs_no_library(tmp_path):
    r = run_python("import fiberfluid as ff; print(ff.__version__, ff.Mode.NONLINEAR.name)",
                   FIBERFLUID_LIBRARY=str(tmp_path / "nope.so"))
    assert r.returncode == 0 and r.stdout.split() == ["0.8.0", "NONLINEAR"]


def test_wrong_version_refused(cc, tmp_path):
    src = tmp_path / "fake.c"
    src.write_text("int fbf_version(void) { return 400; }\n"
                   "const char *fbf_version_string(void) { return \"0.4.0\"; }\n")
    so = tmp_path / "libfake.so"
    subprocess.run([cc, "-shared", "-fPIC", str(src), "-o", str(so)], check=True)
    code = ("import fiberfluid as ff\n"
            "try:\n    ff.load_library()\n"
            "except ff.LibraryVersionError as e:\n    print('LVE', e)\n")
    r = run_python(code, FIBERFLUID_LIBRARY=str(so))
    import fiberfluid  # the header's major.minor (0.8 since issue 23), named in the message

    wanted = ".".join(fiberfluid.__version__.split(".")[:2])
    assert r.stdout.startswith("LVE") and "0.4.0" in r.stdout and wanted in r.stdout, r.stdout + r.stderr
