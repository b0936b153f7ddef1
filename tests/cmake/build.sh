#!/bin/sh
# The CMake build (CMakeLists.txt), beside the Makefile: sh tests/cmake/build.sh [WORK-FOLDER]
# 1. gcc: configure (Ninja when installed, else make) and build the library, the program and the
#    Check suite; the shared library exports fbf_* only (nm -D); ctest runs its suites
#    (FIBERFLUID_TEST_SUITES); cmake --install into a prefix, then the find_package consumer
#    tests/cmake/ (app, app_static, liver_drag) against the exported targets, and C hosts built
#    with the installed fiberfluid.pc (runs without LD_LIBRARY_PATH) and fiberfluid-static.pc
#    (needs no libfiberfluid.so).
# 2. clang: the library and the program (-Werror) with FIBERFLUID_SUITESPARSE and
#    FIBERFLUID_SIMD_DISPATCH OFF: fbf_* only, no SuiteSparse linked, no AVX kernels, the
#    program runs.
# 3. add_subdirectory (tests/cmake/subdir, clang) and FetchContent (tests/cmake/fetch, gcc, from a
#    git clone of HEAD when the checkout is a clean git tree, else SOURCE_DIR): app and app_static
#    build and run.
# Prints one line per check and ends with "N passed, M failed"; exits non-zero when M > 0.
# Environment: CMAKE (default cmake), JOBS (default 2), FBF_MESHES (../shared/meshes).
root=$(cd "$(dirname "$0")/../.." && pwd) || exit 2
CMAKE=${CMAKE:-cmake}
JOBS=${JOBS:-2}
FBF_MESHES=${FBF_MESHES:-$(dirname "$root")/shared/meshes}
export FBF_MESHES
if [ $# -ge 1 ]; then
    work=$1
    mkdir -p "$work" || exit 2
else
    work=$(mktemp -d "${TMPDIR:-/tmp}/fbf-cmake-build.XXXXXX") || exit 2
    trap 'rm -rf "$work"' EXIT HUP INT TERM
fi
log=$work/log
# cmake, ninja and clang (scripts/deps.sh --cmake installs the missing ones; ninja is optional).
for tool in cmake clang; do
    command -v "$tool" > /dev/null 2>&1 || { sh "$root/scripts/deps.sh" --cmake || exit 2; break; }
done
generator=
command -v ninja > /dev/null 2>&1 && generator="-G Ninja"
start=$(date +%s)

passed=0
failed=0
pass() {
    passed=$((passed + 1))
    echo "PASS: $1"
}
fail() {
    failed=$((failed + 1))
    echo "FAIL: $1"
    [ -s "$log" ] && sed -n '1,60s/^/    /p' "$log"
}
check() {
    what=$1
    shift
    if "$@" > "$log" 2>&1; then pass "$what"; else fail "$what"; fi
}

# configure CC BUILD SOURCE [CMAKE-ARGS...]
configure() {
    cc=$1 b=$2 s=$3
    shift 3
    rm -rf "$b"
    # shellcheck disable=SC2086
    CC=$cc "$CMAKE" -S "$s" -B "$b" $generator -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" &&
        "$CMAKE" --build "$b" -j "$JOBS"
}
# only_fbf_exports LIBRARY: every defined dynamic symbol starts with fbf_.
only_fbf_exports() {
    nm -D --defined-only "$1" | awk '{ print $NF }' > "$work/syms" || return 1
    count=$(grep -c '^fbf_' "$work/syms")
    others=$(grep -v '^fbf_' "$work/syms")
    echo "$count fbf_ symbols; others: ${others:-none}"
    [ "$count" -gt 50 ] && [ -z "$others" ]
}

# 1. gcc.
b=$work/gcc
prefix=$work/prefix
check "gcc: configure and build (library, program, Check suite)" \
    configure gcc "$b" "$root" -DFIBERFLUID_BUILD_TESTS=ON
check "gcc: libfiberfluid.so exports fbf_* only" only_fbf_exports "$b/libfiberfluid.so"
check "gcc: the soname is libfiberfluid.so.$(sed -n 's/^#define FBF_VERSION_MAJOR *//p' \
    "$root/include/fiberfluid.h").$(sed -n 's/^#define FBF_VERSION_MINOR *//p' "$root/include/fiberfluid.h")" \
    sh -c "readelf -d '$b/libfiberfluid.so' | grep -q 'SONAME.*libfiberfluid.so.0.[0-9]*\]'"
check "gcc: ctest (the suites of FIBERFLUID_TEST_SUITES)" sh -c "cd '$b' && ctest --output-on-failure"
check "gcc: cmake --install --prefix $prefix" "$CMAKE" --install "$b" --prefix "$prefix"
check "gcc: the installed package builds tests/cmake (find_package, the exported targets)" \
    configure gcc "$work/consumer" "$root/tests/cmake" -DCMAKE_PREFIX_PATH="$prefix" \
    -DFBF_SOURCE_DIR="$root"
check "gcc: app (fiberfluid::fiberfluid) runs with the installed library" sh -c \
    "'$work/consumer/app' && ldd '$work/consumer/app' | grep -q '=> $prefix/lib/libfiberfluid.so'"
check "gcc: app_static runs and needs no libfiberfluid.so" sh -c \
    "'$work/consumer/app_static' && ! readelf -d '$work/consumer/app_static' | grep -q 'NEEDED.*libfiberfluid'"
check "gcc: liver_drag (C++ wrapper) runs" "$work/consumer/liver_drag" "$work/out" "$FBF_MESHES/liver2.obj"
pc() { PKG_CONFIG_LIBDIR=$prefix/lib/pkgconfig pkg-config "$@"; }
pc_host() { # pc_host OUTPUT PKG
    # shellcheck disable=SC2046
    gcc -std=c99 -DFBF_FOUND_VERSION="\"$(pc --modversion "$2")\"" $(pc --cflags "$2") \
        "$root/tests/cmake/main.c" -o "$1" $(pc --libs "$2") && env -u LD_LIBRARY_PATH "$1"
}
check "gcc: a host built with the installed fiberfluid.pc runs without LD_LIBRARY_PATH" \
    pc_host "$work/pc_shared" fiberfluid
if pc_host "$work/pc_static" fiberfluid-static > "$log" 2>&1 &&
    ! ldd "$work/pc_static" | grep -q libfiberfluid; then
    pass "gcc: a host built with fiberfluid-static.pc runs and needs no libfiberfluid.so"
else fail "gcc: a host built with fiberfluid-static.pc runs and needs no libfiberfluid.so"; fi

# 2. clang.
b=$work/clang
check "clang: configure and build (library, program; SuiteSparse and SIMD dispatch OFF)" \
    configure clang "$b" "$root" -DFIBERFLUID_BUILD_TESTS=OFF -DFIBERFLUID_SUITESPARSE=OFF \
    -DFIBERFLUID_SIMD_DISPATCH=OFF
check "clang: libfiberfluid.so exports fbf_* only" only_fbf_exports "$b/libfiberfluid.so"
check "clang: FIBERFLUID_SUITESPARSE=OFF links no SuiteSparse" sh -c \
    "! readelf -d '$b/libfiberfluid.so' | grep -Eq 'NEEDED.*(cholmod|klu)'"
check "clang: FIBERFLUID_SIMD_DISPATCH=OFF builds no AVX kernels (the gcc build has them)" sh -c \
    "nm '$work/gcc/libfiberfluid.a' | grep -q '_avx2\$' && ! nm '$b/libfiberfluid.a' | grep -q '_avx'"
check "clang: the program runs (fiberfluid --version)" "$b/fiberfluid" --version

# 3. add_subdirectory and FetchContent.
check "add_subdirectory (clang): tests/cmake/subdir configures and builds" \
    configure clang "$work/subdir" "$root/tests/cmake/subdir" -DFBF_SOURCE_DIR="$root"
check "add_subdirectory: app and app_static run" sh -c "'$work/subdir/app' && '$work/subdir/app_static'"
check "add_subdirectory: its libfiberfluid.so exports fbf_* only" \
    only_fbf_exports "$work/subdir/fiberfluid/libfiberfluid.so"
fetch_args="-DFBF_SOURCE_DIR=$root"
how="SOURCE_DIR $root"
if git -C "$root" rev-parse HEAD > /dev/null 2>&1 && [ -z "$(git -C "$root" status --porcelain)" ]; then
    fetch_args="-DFBF_FETCH_GIT=file://$root -DFBF_FETCH_TAG=$(git -C "$root" rev-parse HEAD)"
    how="GIT_REPOSITORY file://$root at HEAD"
fi
# shellcheck disable=SC2086
check "FetchContent (gcc, $how): tests/cmake/fetch configures and builds" \
    configure gcc "$work/fetch" "$root/tests/cmake/fetch" $fetch_args
check "FetchContent: app and app_static run" sh -c "'$work/fetch/app' && '$work/fetch/app_static'"

echo "$passed passed, $failed failed ($(($(date +%s) - start)) s)"
[ "$failed" -eq 0 ]
