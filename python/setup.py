"""The build hook of the fiberfluid package (the metadata is in pyproject.toml).

Inside a fiberfluid checkout (this directory's parent has the Makefile and
include/fiberfluid.h), building the package runs ``make -C <checkout> lib`` and copies the shared
library into the package, so that the installed package is self-contained. Outside a checkout
(or with FIBERFLUID_NO_BUILD=1) nothing is built and the package finds a library at run time.

Environment:
  FIBERFLUID_NO_BUILD=1   do not run make and bundle no library
  FIBERFLUID_BUILD=dir    the make BUILD directory, relative to the checkout (default: build)
  FIBERFLUID_MAKE         the make program (default: make)
  MAKEFLAGS               as usual (e.g. -j2)
"""

import os
import shutil
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

HERE = Path(__file__).resolve().parent
CHECKOUT = HERE.parent
LIBNAME = "libfiberfluid.so"


def _in_checkout() -> bool:
    return (CHECKOUT / "Makefile").is_file() and (CHECKOUT / "include" / "fiberfluid.h").is_file()


def _bundle() -> bool:
    return _in_checkout() and os.environ.get("FIBERFLUID_NO_BUILD", "") in ("", "0")


class BuildPyWithLibrary(build_py):
    """build_py, then make the C library and copy it into the package."""

    def run(self):
        super().run()
        dest = Path(self.build_lib) / "fiberfluid" / LIBNAME
        if dest.exists() or dest.is_symlink():
            dest.unlink()  # never ship a stale copy from an earlier build
        if not _bundle():
            self.announce("fiberfluid: no checkout around (or FIBERFLUID_NO_BUILD): "
                          "no library bundled; it is found at run time", level=2)
            return
        build = os.environ.get("FIBERFLUID_BUILD", "build")
        make = os.environ.get("FIBERFLUID_MAKE", "make")
        cmd = [make, "-C", str(CHECKOUT), f"BUILD={build}", "lib"]
        self.announce("fiberfluid: " + " ".join(cmd), level=2)
        try:
            subprocess.run(cmd, check=True)
        except (OSError, subprocess.CalledProcessError) as e:
            raise SystemExit(
                f"fiberfluid: building the C library failed ({' '.join(cmd)}: {e}). Install a C "
                "compiler and the library's dependencies (make deps in the checkout), or set "
                "FIBERFLUID_NO_BUILD=1 to install without a bundled library and point "
                "FIBERFLUID_LIBRARY at one."
            )
        lib = (CHECKOUT / build / LIBNAME).resolve()  # the real file behind the symlinks
        if not lib.is_file():
            raise SystemExit(f"fiberfluid: make succeeded but {CHECKOUT / build / LIBNAME} is missing")
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(lib, dest)  # one regular file: wheels hold no symlinks
        os.chmod(dest, 0o755)
        self.announce(f"fiberfluid: bundled {lib} as {dest}", level=2)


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


CMDCLASS = {"build_py": BuildPyWithLibrary}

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
