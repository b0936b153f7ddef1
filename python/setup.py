"""The build hook of the fiberfluid package (the metadata is in pyproject.toml).

The C sources come from one of two places: a fiberfluid checkout (this directory's parent has
the Makefile and include/fiberfluid.h: ``pip install ./python``), or the sdist's own copy in
``csrc/`` (the sdist command copies the Makefile, LICENSE, include/, src/, cli/ and
examples/common/ there). Building the package runs ``make -C <sources> python-pkg`` and copies
two files into it: the library (``fiberfluid/libfiberfluid.so``) and the command line
(``fiberfluid/bin/fiberfluid``, run path ``$ORIGIN/..``; pip installs the ``fiberfluid`` command,
``fiberfluid._cli:main``, which runs it). An editable install (``pip install -e ./python``) runs
``make all`` in the checkout and copies nothing: the package then finds the checkout's
``build/libfiberfluid.so`` and ``build/fiberfluid`` (see ``_lib.py`` and ``_cli.py``).

pip shows what this prints only with ``pip install -v``; make runs with one job per core unless
MAKEFLAGS already sets -j.

Environment:
  FIBERFLUID_NO_BUILD=1   do not run make and bundle nothing (the library is found at run time)
  FIBERFLUID_BUILD=dir    the make BUILD directory, relative to the sources (default: build)
  FIBERFLUID_MAKE         the make program (default: make)
  MAKEFLAGS               as usual (e.g. -j2)
"""

import os
import shutil
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.command.sdist import sdist
from setuptools.dist import Distribution

HERE = Path(__file__).resolve().parent
SDIST_SOURCES = HERE / "csrc"
LIBNAME = "libfiberfluid.so"
PROGRAM = "fiberfluid"
# What the sdist carries of the checkout (relative paths; folders are copied whole).
C_TREE = ["Makefile", "LICENSE", "include", "src", "cli", "examples/common", "scripts/deps.sh"]


def _is_sources(d: Path) -> bool:
    return (d / "Makefile").is_file() and (d / "include" / "fiberfluid.h").is_file()


def _sources():
    """The folder holding the C sources and the Makefile, or None."""
    for d in (SDIST_SOURCES, HERE.parent):
        if _is_sources(d):
            return d
    return None


def _bundle() -> bool:
    return _sources() is not None and os.environ.get("FIBERFLUID_NO_BUILD", "") in ("", "0")


def _say(msg: str) -> None:
    # pip shows a build's output only with -v; then these lines say where the time goes.
    print("fiberfluid: " + msg, flush=True)


def _make(src: Path, build: str, target: str) -> None:
    make = os.environ.get("FIBERFLUID_MAKE", "make")
    cmd = [make, "-C", str(src), f"BUILD={build}"]
    if "-j" not in os.environ.get("MAKEFLAGS", ""):
        cmd.append(f"-j{os.cpu_count() or 1}")
    cmd.append(target)
    _say("building the C library and the command line (about 40 s on one core): " + " ".join(cmd))
    try:
        subprocess.run(cmd, check=True)
    except (OSError, subprocess.CalledProcessError) as e:
        raise SystemExit(
            f"fiberfluid: building the C library failed ({' '.join(cmd)}: {e}). Install a C "
            "compiler, make and the library's dependencies (SuiteSparse, libccd: make deps in "
            "the checkout, or scripts/deps.sh), or set FIBERFLUID_NO_BUILD=1 to install without "
            "a bundled library and point FIBERFLUID_LIBRARY at one."
        )


def _copy(src: Path, dest: Path) -> None:
    real = src.resolve()  # the real file behind any symlink: wheels hold no symlinks
    if not real.is_file():
        raise SystemExit(f"fiberfluid: make succeeded but {src} is missing")
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(real, dest)
    os.chmod(dest, 0o755)
    _say(f"bundled {src} as {dest}")


class BuildPyWithLibrary(build_py):
    """build_py, then make the C library and the program and copy them into the package."""

    def run(self):
        super().run()
        pkg = Path(self.build_lib) / "fiberfluid"
        for stale in (pkg / LIBNAME, pkg / "bin" / PROGRAM):
            if stale.exists() or stale.is_symlink():
                stale.unlink()  # never ship a stale copy from an earlier build
        if not _bundle():
            _say("no C sources around (or FIBERFLUID_NO_BUILD): nothing bundled; the library "
                 "is found at run time (FIBERFLUID_LIBRARY, or where the dynamic linker looks)")
            return
        src = _sources()
        build = os.environ.get("FIBERFLUID_BUILD", "build")
        if getattr(self, "editable_mode", False):
            # The package runs from python/src: it finds the checkout's build/ itself (the
            # library and the program that plain `make` builds there).
            _make(src, build, "all")
            _say(f"editable install: the package uses {src / build} (no copy)")
            return
        _make(src, build, "python-pkg")
        out = src / build / "pkg"
        _copy(out / LIBNAME, pkg / LIBNAME)
        _copy(out / PROGRAM, pkg / "bin" / PROGRAM)


class SdistWithSources(sdist):
    """The sdist also carries the C sources (csrc/) so that it builds on its own."""

    def make_release_tree(self, base_dir, files):
        super().make_release_tree(base_dir, files)
        src = _sources()
        if src is None:
            raise SystemExit("fiberfluid: an sdist needs the C sources (a checkout or csrc/)")
        dest = Path(base_dir) / "csrc"
        for rel in C_TREE:
            a, b = src / rel, dest / rel
            b.parent.mkdir(parents=True, exist_ok=True)
            if a.is_dir():
                shutil.copytree(a, b, ignore=shutil.ignore_patterns("*.o", "*.d", "__pycache__"))
            else:
                shutil.copy2(a, b)
        shutil.copy2(src / "LICENSE", Path(base_dir) / "LICENSE")
        _say(f"the sdist carries the C sources of {src} in csrc/")


class BinaryDistribution(Distribution):
    """With a bundled library the package is platform-specific: it is built into the platform
    library folder (platlib), so that a wheel holds it at its root (Root-Is-Purelib: false)."""

    def has_ext_modules(self):
        return _bundle()


try:  # setuptools >= 70.1 has its own; before, the wheel package provides it
    from setuptools.command.bdist_wheel import bdist_wheel
except ImportError:  # pragma: no cover - older setuptools
    try:
        from wheel.bdist_wheel import bdist_wheel
    except ImportError:  # no wheel package: no wheels to tag
        bdist_wheel = None


CMDCLASS = {"build_py": BuildPyWithLibrary, "sdist": SdistWithSources}

if bdist_wheel is not None:

    class BdistWheelPlatform(bdist_wheel):
        """A wheel with a bundled library is platform-specific but not tied to a Python: the
        .so is loaded by ctypes, not imported as an extension module, so one wheel serves every
        Python 3 (py3-none-<platform>). Without a bundled library the wheel is py3-none-any."""

        def finalize_options(self):
            super().finalize_options()
            self.root_is_pure = not _bundle()

        def get_tag(self):
            python, abi, plat = super().get_tag()
            if _bundle():
                return "py3", "none", plat
            return python, abi, plat

    CMDCLASS["bdist_wheel"] = BdistWheelPlatform


setup(cmdclass=CMDCLASS, distclass=BinaryDistribution)
