#!/bin/sh
# Installation checks (issue 14): sh tests/cmake/run.sh BUILD   (BUILD: a build folder without
# SANITIZE, e.g. build; a consumer built without the sanitizers cannot load a sanitized library).
# 1. make install DESTDIR= PREFIX=<tmp>/prefix installs the headers, both libraries, the .pc file
#    and the CMake package; pkg-config finds them, a C host built with `pkg-config --cflags --libs
#    fiberfluid` runs without LD_LIBRARY_PATH (the .pc's rpath), and one built with
#    `pkg-config --libs fiberfluid-static` runs and needs no libfiberfluid.so.
# 2. The CMake project tests/cmake/ (find_package(fiberfluid 0.8 REQUIRED)) is configured with
#    -DCMAKE_PREFIX_PATH=<tmp>/prefix, built and run: main.c against fiberfluid::fiberfluid and
#    fiberfluid::fiberfluid_static, and examples/cpp/liver_drag.cpp (the C++ wrapper).
# 3. find_package accepts no version and this minor series, refuses another (0.7, 0.9 for 0.8).
# 4. make uninstall (same variables) leaves no file in the prefix.
# 5. Relocation: installed with DESTDIR=<tmp>/stage PREFIX=/opt/fbf and a multiarch
#    LIBDIR=/opt/fbf/lib/<arch>, the package found under <tmp>/stage/opt/fbf builds and runs
#    the consumer (its paths come from the config file's own location); uninstalled again.
# Prints one line per check and ends with "N passed, M failed"; exits non-zero when M > 0.
# Environment: FBF_MESHES (default ../shared/meshes beside the checkout), MAKE (default make),
# CMAKE (default cmake), CC (default cc).

if [ $# -ne 1 ]; then
    echo "usage: $0 BUILD-FOLDER (e.g. build)" >&2
    exit 2
fi
build=$1
root=$(cd "$(dirname "$0")/../.." && pwd) || exit 2
MAKE=${MAKE:-make}
CMAKE=${CMAKE:-cmake}
CC=${CC:-cc}
FBF_MESHES=${FBF_MESHES:-$(dirname "$root")/shared/meshes}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/fbf-cmake.XXXXXX") || exit 2
trap 'rm -rf "$tmp"' EXIT HUP INT TERM
prefix=$tmp/prefix
log=$tmp/log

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
# check WHAT COMMAND...: passes when COMMAND succeeds (its output in $log, shown on failure).
check() {
    what=$1
    shift
    if "$@" > "$log" 2>&1; then pass "$what"; else fail "$what"; fi
}
# check_fails WHAT COMMAND...: passes when COMMAND fails.
check_fails() {
    what=$1
    shift
    if "$@" > "$log" 2>&1; then fail "$what (it succeeded)"; else pass "$what"; fi
}
fbf_make() { "$MAKE" -C "$root" --no-print-directory BUILD="$build" "$@"; }
# The files and links under a folder, one per line, sorted.
files_in() { (cd "$1" 2> /dev/null && find . \( -type f -o -type l \) | sort); }

part() { sed -n "s/^#define FBF_VERSION_$1 *\([0-9][0-9]*\).*/\1/p" "$root/include/fiberfluid.h"; }
major=$(part MAJOR)
minor=$(part MINOR)
version=$major.$minor.$(part PATCH)

# 1. install, pkg-config.
check "make install DESTDIR= PREFIX=$prefix" fbf_make install DESTDIR= PREFIX="$prefix"
files_in "$prefix" > "$tmp/installed"
: > "$log"
for f in include/fiberfluid.h include/fiberfluid.hpp include/fiberfluid/paper.h \
    lib/libfiberfluid.a "lib/libfiberfluid.so.$version" lib/libfiberfluid.so \
    lib/pkgconfig/fiberfluid.pc lib/pkgconfig/fiberfluid-static.pc lib/cmake/fiberfluid/fiberfluid-config.cmake \
    lib/cmake/fiberfluid/fiberfluid-config-version.cmake; do
    grep -qx "./$f" "$tmp/installed" || echo "missing: $f" >> "$log"
done
# The command-line program, when the Makefile defines CLI_BIN (its cli/ section).
cli_bin=$("$MAKE" -s -C "$root" --no-print-directory BUILD="$build" \
    --eval 'fbf-print-cli-bin: ; @echo $(CLI_BIN)' fbf-print-cli-bin 2> /dev/null)
if [ -n "$cli_bin" ]; then
    cli_name=$(basename "$cli_bin")
    grep -qx "./bin/$cli_name" "$tmp/installed" && [ -x "$prefix/bin/$cli_name" ] ||
        echo "missing: bin/$cli_name (CLI_BIN = $cli_bin)" >> "$log"
fi
if [ -s "$log" ]; then
    fail "the install holds the headers, libraries, .pc file and CMake package"
else
    count=$(wc -l < "$tmp/installed" | tr -d ' ')
    what="the headers, libraries, .pc file, CMake package${cli_bin:+ and bin/$cli_name}"
    pass "the install holds $what ($count files)"
fi

pc() { PKG_CONFIG_LIBDIR=$prefix/lib/pkgconfig pkg-config "$@"; }
# pc_host OUTPUT PKG [--static]: main.c built with `pkg-config --cflags --libs [--static] PKG`
# alone, run with LD_LIBRARY_PATH unset (fiberfluid.pc's rpath finds the library).
pc_host() {
    # shellcheck disable=SC2046
    $CC -std=c99 -DFBF_FOUND_VERSION="\"$(pc --modversion "$2")\"" \
        $(pc --cflags "$2") "$root/tests/cmake/main.c" -o "$1" $(pc --libs $3 "$2") &&
        env -u LD_LIBRARY_PATH "$1"
}
if command -v pkg-config > /dev/null 2>&1; then
    check "pkg-config: fiberfluid $version" test "$(pc --modversion fiberfluid 2>&1)" = "$version"
    check "pkg-config: fiberfluid-static $version" \
        test "$(pc --modversion fiberfluid-static 2>&1)" = "$version"
    check "pkg-config --cflags is -I$prefix/include" \
        test "$(pc --cflags fiberfluid | tr -d ' ')" = "-I$prefix/include"
    check "a C host built with pkg-config --cflags --libs fiberfluid runs without LD_LIBRARY_PATH" \
        pc_host "$tmp/pc_shared" fiberfluid
    check "it runs with the installed libfiberfluid.so (the .pc's rpath)" sh -c \
        "env -u LD_LIBRARY_PATH ldd '$tmp/pc_shared' | grep -q '=> $prefix/lib/libfiberfluid.so'"
    check "a C host built with pkg-config --libs fiberfluid-static runs" \
        pc_host "$tmp/pc_static" fiberfluid-static
    check "a C host built with pkg-config --static --libs fiberfluid-static runs" \
        pc_host "$tmp/pc_static2" fiberfluid-static --static
    check "the fiberfluid-static host needs no libfiberfluid.so (ldd, readelf)" sh -c \
        "! ldd '$tmp/pc_static' | grep -q libfiberfluid && ! ldd '$tmp/pc_static2' | grep -q libfiberfluid &&
         ! readelf -d '$tmp/pc_static' | grep -q 'NEEDED.*libfiberfluid'"
else
    echo "pkg-config is not installed (make deps installs it)" > "$log"
    fail "pkg-config"
fi

# 2. The CMake consumer.
consumer() { # consumer BUILD-FOLDER PREFIX-PATH
    "$CMAKE" -S "$root/tests/cmake" -B "$1" -DCMAKE_PREFIX_PATH="$2" -DFBF_SOURCE_DIR="$root" \
        -DCMAKE_BUILD_TYPE=Release && "$CMAKE" --build "$1" -j 2
}
check "cmake configures and builds tests/cmake against $prefix" consumer "$tmp/consumer" "$prefix"
check "app (fiberfluid::fiberfluid) runs" "$tmp/consumer/app"
check "app runs with the installed libfiberfluid.so" sh -c \
    "ldd '$tmp/consumer/app' | grep -q '=> $prefix/lib/libfiberfluid.so'"
check "app_static (fiberfluid::fiberfluid_static) runs" "$tmp/consumer/app_static"
check "app_static does not need libfiberfluid.so" sh -c \
    "! readelf -d '$tmp/consumer/app_static' | grep -q 'NEEDED.*libfiberfluid'"
check "liver_drag (examples/cpp, the C++ wrapper through fiberfluid::fiberfluid) runs" \
    "$tmp/consumer/liver_drag" "$tmp/out" "$FBF_MESHES/liver2.obj"
check "liver_drag wrote liver_drag.obj" test -s "$tmp/out/liver_drag.obj"

# 3. Versions.
mkdir -p "$tmp/version"
find_version() { # find_version VERSION: configures a project with find_package(fiberfluid VERSION)
    {
        echo 'cmake_minimum_required(VERSION 3.13)'
        echo 'project(v LANGUAGES NONE)'
        echo "find_package(fiberfluid $1 REQUIRED)"
    } > "$tmp/version/CMakeLists.txt"
    rm -rf "$tmp/version/b"
    "$CMAKE" -S "$tmp/version" -B "$tmp/version/b" -DCMAKE_PREFIX_PATH="$prefix"
}
check "find_package(fiberfluid) (no version)" find_version ""
check "find_package(fiberfluid $major.$minor)" find_version "$major.$minor"
check "find_package(fiberfluid $version EXACT)" find_version "$version EXACT"
range=$major.$minor...$major.$((minor + 3))
check "find_package(fiberfluid $range)" find_version "$range"
if [ "$major" = 0 ]; then
    check_fails "find_package(fiberfluid 0.$((minor + 1))) is refused (another ABI)" \
        find_version "0.$((minor + 1))"
    if [ "$minor" -gt 0 ]; then
        check_fails "find_package(fiberfluid 0.$((minor - 1))) is refused (another ABI)" \
            find_version "0.$((minor - 1))"
    fi
else
    check_fails "find_package(fiberfluid $((major + 1))) is refused" find_version "$((major + 1))"
fi

# 4. uninstall.
check "make uninstall DESTDIR= PREFIX=$prefix" fbf_make uninstall DESTDIR= PREFIX="$prefix"
files_in "$prefix" > "$log"
if [ -s "$log" ]; then fail "the prefix holds no file after make uninstall"; else
    pass "the prefix holds no file after make uninstall"; fi
find "$prefix" -name '*fiberfluid*' > "$log"
if [ -s "$log" ]; then fail "no fiberfluid folder is left"; else
    pass "no fiberfluid folder is left"; fi

# 5. A staged, multiarch install, used where it was staged.
arch=$("$CC" -print-multiarch 2> /dev/null)
arch=${arch:-multiarch}
stage=$tmp/stage
check "make install DESTDIR=$stage PREFIX=/opt/fbf LIBDIR=/opt/fbf/lib/$arch" \
    fbf_make install DESTDIR="$stage" PREFIX=/opt/fbf LIBDIR="/opt/fbf/lib/$arch"
check "pkg-config: libdir=\${prefix}/lib/$arch" grep -qx "libdir=\${prefix}/lib/$arch" \
    "$stage/opt/fbf/lib/$arch/pkgconfig/fiberfluid.pc"
check "the staged package configures and builds the consumer" \
    consumer "$tmp/consumer2" "$stage/opt/fbf"
check "its app runs with the staged library" sh -c \
    "'$tmp/consumer2/app' &&
     ldd '$tmp/consumer2/app' | grep -q '=> $stage/opt/fbf/lib/$arch/libfiberfluid.so'"
check "make uninstall DESTDIR=$stage PREFIX=/opt/fbf LIBDIR=/opt/fbf/lib/$arch" \
    fbf_make uninstall DESTDIR="$stage" PREFIX=/opt/fbf LIBDIR="/opt/fbf/lib/$arch"
files_in "$stage" > "$log"
if [ -s "$log" ]; then fail "the stage holds no file after make uninstall"; else
    pass "the stage holds no file after make uninstall"; fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
