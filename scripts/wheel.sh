#!/bin/sh
# scripts/wheel.sh [OUT-DIR]: the Python package as a manylinux wheel that installs anywhere
# (make wheel). pip wheel ./python builds the library and the command line from this checkout
# into a linux_x86_64 wheel (python/setup.py: make python-pkg); auditwheel repair then copies
# the libraries they need beyond glibc (SuiteSparse, libccd, METIS, OpenBLAS, gfortran, gomp...)
# into the wheel (fiberfluid.libs/, renamed with a hash), points the bundled library's run path
# at them and gives the wheel the manylinux tag of the oldest glibc it needs.
# OUT-DIR (default build/wheel) receives fiberfluid-*-manylinux_*.whl; OUT-DIR/raw the wheel
# before repair (tests/wheel/run.sh uses it to check that its sandbox hides the system libraries).
# The tools (auditwheel, patchelf, setuptools, wheel, build: tests/wheel/run.sh makes the sdist) come from PyPI into a virtual environment,
# FBF_WHEEL_TOOLS (default build/wheel-tools). PYTHON: the interpreter it is made from.
set -eu
cd "$(dirname "$0")/.."
out=${1:-build/wheel}
tools=${FBF_WHEEL_TOOLS:-build/wheel-tools}
python=${PYTHON:-python3}

test -x "$tools/bin/python" || "$python" -m venv "$tools"
echo "wheel: the tools in $tools (auditwheel, patchelf, setuptools, wheel, build from PyPI)"
"$tools/bin/python" -m pip install -q --disable-pip-version-check \
    auditwheel patchelf "setuptools>=70.1" wheel build

rm -rf "$out/raw" && mkdir -p "$out/raw"
rm -f "$out"/fiberfluid-*.whl
echo "wheel: pip wheel ./python (make python-pkg in this checkout)"
# No build isolation: the tools venv has setuptools and wheel, which saves a download per run.
"$tools/bin/python" -m pip wheel -q --disable-pip-version-check --no-deps --no-build-isolation \
    -w "$out/raw" ./python
raw=$(ls "$out"/raw/fiberfluid-*.whl)
echo "wheel: auditwheel repair $raw"
# --strip: the grafted libraries and ours without their debugging symbols (16 MB instead of 50).
PATH="$(cd "$tools/bin" && pwd):$PATH" "$tools/bin/auditwheel" repair --strip -w "$out" "$raw" \
    >"$out/repair.log" 2>&1 || { cat "$out/repair.log"; echo "wheel: auditwheel repair failed"; exit 1; }
echo "wheel: $(grep -c 'Stripping symbols from fiberfluid.libs/' "$out/repair.log") libraries grafted" \
    "into fiberfluid.libs/ (log: $out/repair.log)"
ls "$out"/fiberfluid-*manylinux*.whl
