#!/bin/sh
# The wheel that installs anywhere (.ci/run "== the wheel"; needs root for the sandbox).
# Usage: tests/wheel/run.sh [WHEEL-DIR [SNIPPET.py]]
#   WHEEL-DIR  what scripts/wheel.sh wrote (default build/wheel; built when it holds no wheel)
#   SNIPPET    the Python run from the installed wheel in the sandbox, from the checkout's root
#              (.ci/run passes README.md's snippet, extracted by scripts/readme_snippets.sh with
#              EXTRACT=; default tests/wheel/snippet.py, a stand-in that needs no mesh file)
# Checks:
#   1. auditwheel show: the wheel is manylinux;
#   2. ldd of the installed library and program: only the wheel's own libraries
#      (fiberfluid.libs/) and glibc (and libgcc_s, which manylinux allows);
#   3. the sandbox: a private mount namespace (unshare -m) where every system library the
#      unrepaired library needs beyond glibc (SuiteSparse, libccd, METIS, BLAS, gfortran...) is
#      /dev/null; the unrepaired library must FAIL to load there (so the hiding works), the
#      installed wheel must run SNIPPET and `fiberfluid --version` there with LD_LIBRARY_PATH
#      empty, and the stand-in snippet prints the same as the checkout's library outside;
#   4. the sdist carries the C sources and `pip install <sdist>` builds from them alone;
#   5. an editable install (pip install -e ./python) finds the checkout's library and program.
set -u
cd "$(dirname "$0")/../.."
dir=${1:-build/wheel}
snippet=${2:-tests/wheel/snippet.py}
tools=${FBF_WHEEL_TOOLS:-build/wheel-tools}
python=${PYTHON:-python3}
work=$(mktemp -d /tmp/fbf-wheel.XXXXXX)
start=$(date +%s)
failures=0
fail() { echo "test-wheel: FAILED ($(($(date +%s) - start)) s): $*"; failures=$((failures + 1)); }
pass() { echo "test-wheel: ok ($(($(date +%s) - start)) s): $*"; }
pip_q() { "$@" -q --disable-pip-version-check; }
snippet=$(cd "$(dirname "$snippet")" && pwd)/$(basename "$snippet")
repo=$(pwd)
standin=$repo/tests/wheel/snippet.py # the sdist's check runs it outside the checkout

ls "$dir"/fiberfluid-*manylinux*.whl >/dev/null 2>&1 || sh scripts/wheel.sh "$dir" >"$work/wheel.log" 2>&1 ||
    { cat "$work/wheel.log"; echo "test-wheel: FAILED: scripts/wheel.sh"; exit 1; }
wheel=$(ls "$dir"/fiberfluid-*manylinux*.whl)
raw=$(ls "$dir"/raw/fiberfluid-*linux_*.whl)

# 1. the tag
if "$tools/bin/auditwheel" show "$wheel" >"$work/show.txt" 2>&1 &&
    grep -q 'platform tag: "manylinux_2_[0-9]*_x86_64"' "$work/show.txt"; then
    pass "auditwheel show: $(grep -o 'platform tag: "[^"]*"' "$work/show.txt" | head -1)"
else cat "$work/show.txt"; fail "auditwheel show does not say manylinux"; fi

# A fresh virtual environment with the wheel (numpy from PyPI or pip's cache).
"$python" -m venv "$work/venv" && pip_q "$work/venv/bin/python" -m pip install "$wheel" ||
    { echo "test-wheel: FAILED: installing $wheel"; exit 1; }
site=$("$work/venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["platlib"])')
lib=$site/fiberfluid/libfiberfluid.so
prog=$site/fiberfluid/bin/fiberfluid

# 2. ldd: every library resolves into the wheel, or is glibc / libgcc_s / the vdso.
glibc='^(linux-vdso\.so|libc\.so|libm\.so|libpthread\.so|libdl\.so|librt\.so|ld-linux-x86-64\.so|libgcc_s\.so)'
for f in "$lib" "$prog"; do
    env -u LD_LIBRARY_PATH ldd "$f" >"$work/ldd.txt" 2>&1
    bad=$(awk '{print $1, $3}' "$work/ldd.txt" | grep -v -E "$glibc" | grep -v "^/" |
        grep -v -F "$site/fiberfluid" || true)
    if [ -z "$bad" ] && ! grep -q "not found" "$work/ldd.txt" &&
        grep -q "$site/fiberfluid/.*fiberfluid.libs/libcholmod-" "$work/ldd.txt"; then
        pass "ldd $(basename "$f"): only fiberfluid.libs/ and glibc"
    else cat "$work/ldd.txt"; fail "ldd $(basename "$f") resolves outside the wheel: $bad"; fi
done

# 3. The sandbox. The files to hide: what the unrepaired library resolves to beyond glibc.
"$python" -m zipfile -e "$raw" "$work/raw" || fail "unpacking $raw"
rawlib=$work/raw/fiberfluid/libfiberfluid.so
hide=$(env -u LD_LIBRARY_PATH ldd "$rawlib" | awk '$3 ~ /^\// {print $1, $3}' | grep -v -E "$glibc" |
    while read -r _ path; do readlink -f "$path"; done | sort -u)
count=$(echo "$hide" | grep -c .)
if [ "$count" -ge 5 ] && echo "$hide" | grep -q cholmod && echo "$hide" | grep -q ccd; then
    pass "the sandbox hides $count system libraries ($(echo "$hide" | xargs -n1 basename | tr '\n' ' '))"
else fail "the unrepaired library's system libraries: $hide"; fi
cat >"$work/sandbox.sh" <<EOF
for f in $(echo "$hide" | tr '\n' ' '); do mount --bind /dev/null "\$f" || exit 99; done
cd "\${SANDBOX_DIR:-$work}" && exec env -u LD_LIBRARY_PATH -u FIBERFLUID_LIBRARY -u PYTHONPATH LD_LIBRARY_PATH= "\$@"
EOF
sandbox() { unshare -m sh "$work/sandbox.sh" "$@"; }
if ! sandbox true; then
    fail "no sandbox: unshare -m and mount --bind need root (CI runs as root)"
else
    if sandbox "$work/venv/bin/python" -c "import ctypes; ctypes.CDLL('$rawlib')" >"$work/raw.txt" 2>&1; then
        fail "the unrepaired library loads in the sandbox: the system libraries are not hidden"
    else pass "the unrepaired library fails in the sandbox ($(tail -1 "$work/raw.txt" | cut -c1-90))"; fi
    # From the checkout's root, where a reader pastes README's snippet (it reads ../shared/meshes).
    if SANDBOX_DIR=$repo sandbox "$work/venv/bin/python" "$snippet" >"$work/snippet.txt" 2>&1; then
        pass "the snippet from the wheel in the sandbox: $(tail -1 "$work/snippet.txt")"
    else cat "$work/snippet.txt"; fail "the snippet from the wheel in the sandbox"; fi
    v() { sed -n "s/^#define FBF_VERSION_$1 *\([0-9]*\).*/\1/p" include/fiberfluid.h; }
    want="fiberfluid $(v MAJOR).$(v MINOR).$(v PATCH)"
    got=$(sandbox "$work/venv/bin/fiberfluid" --version 2>&1)
    if [ "$got" = "$want" ]; then pass "fiberfluid --version from the wheel in the sandbox: $got"
    else fail "fiberfluid --version in the sandbox: '$got', not '$want'"; fi
    if [ "$snippet" = "$repo/tests/wheel/snippet.py" ] && [ -e build/libfiberfluid.so ]; then
        # The same numbers through the checkout's library, outside the sandbox.
        ref=$(cd "$work" && FIBERFLUID_LIBRARY=$repo/build/libfiberfluid.so "$work/venv/bin/python" "$snippet" 2>&1)
        if [ "$ref" = "$(cat "$work/snippet.txt")" ]; then pass "the wheel prints what build/libfiberfluid.so prints"
        else fail "the wheel prints '$(cat "$work/snippet.txt")', build/libfiberfluid.so '$ref'"; fi
    fi
fi

# 4. The sdist: the C sources inside, and pip builds it alone (outside the checkout).
mkdir -p "$work/sdist"
if "$tools/bin/python" -m build --sdist --no-isolation -o "$work/sdist" ./python >"$work/sdist.log" 2>&1; then
    sdist=$(ls "$work"/sdist/fiberfluid-*.tar.gz)
    tar tzf "$sdist" >"$work/sdist.txt"
    missing=""
    for f in csrc/Makefile csrc/LICENSE csrc/include/fiberfluid.h csrc/src/body.c csrc/cli/main.c \
        csrc/examples/common/svg.h LICENSE setup.py; do
        grep -q "^fiberfluid-[^/]*/$f\$" "$work/sdist.txt" || missing="$missing $f"
    done
    if [ -z "$missing" ]; then pass "the sdist carries the C sources ($(grep -c '\.c$' "$work/sdist.txt") .c files)"
    else fail "the sdist lacks$missing"; fi
    pip_q "$work/venv/bin/python" -m pip uninstall -y fiberfluid
    if (cd "$work" && "$work/venv/bin/python" -m pip install -v --disable-pip-version-check --no-deps \
        "$sdist") >"$work/sdist-install.log" 2>&1 &&
        grep -q "bundled .*/csrc/build/pkg/libfiberfluid.so" "$work/sdist-install.log" &&
        (cd "$work" && env -u FIBERFLUID_LIBRARY "$work/venv/bin/python" "$standin") >"$work/s.txt" 2>&1 &&
        "$work/venv/bin/fiberfluid" --version >/dev/null; then
        pass "pip install <sdist> built the library from csrc/ and runs the stand-in snippet"
    else tail -30 "$work/sdist-install.log"; cat "$work/s.txt" 2>/dev/null; fail "pip install <sdist>"; fi
else tail -20 "$work/sdist.log"; fail "python -m build --sdist ./python"; fi

# 5. Editable: the package runs from python/src and finds the checkout's build/.
pip_q "$work/venv/bin/python" -m pip uninstall -y fiberfluid
if pip_q "$work/venv/bin/python" -m pip install --no-deps -e ./python >"$work/editable.log" 2>&1; then
    got=$(cd "$work" && env -u FIBERFLUID_LIBRARY "$work/venv/bin/python" -c \
        'import fiberfluid as ff; print(ff.__file__); print(ff.library_path())' 2>&1)
    if [ "$got" = "$(printf '%s\n%s' "$repo/python/src/fiberfluid/__init__.py" "$repo/build/libfiberfluid.so")" ] &&
        "$work/venv/bin/fiberfluid" --version >/dev/null; then
        pass "the editable install uses python/src and build/libfiberfluid.so, and fiberfluid runs"
    else fail "the editable install: $got"; fi
else cat "$work/editable.log"; fail "pip install -e ./python"; fi

rm -rf "$work"
if [ "$failures" -ne 0 ]; then echo "test-wheel: $failures FAILED"; exit 1; fi
echo "test-wheel: passed ($wheel, $(($(date +%s) - start)) s)"
