#!/bin/sh
# Embedding checks on a built library (run by `make test` after the Check suites):
#   sh tests/embedding.sh BUILD        (BUILD: build or build/san)
# 1. libfiberfluid.so and libfiberfluid.a define no global symbol outside fbf_* / FBF_*, and the
#    soname follows the version in include/fiberfluid.h.
# 2. include/fiberfluid.h and include/fiberfluid/paper.h compile on their own as C99 and C++11
#    with every warning an error, and a C++ program using them links against the static library
#    and runs.
# 3. A C program using only the public header links against the shared library and runs.
# Prints one line per check and ends with "N passed, M failed"; exits non-zero when M > 0.
# Environment: CC (default cc), CXX (default c++), LDSAN (extra flags for compiling and linking
# the test programs; when unset, -fsanitize=address,undefined if BUILD's path contains "san").

if [ $# -ne 1 ]; then
    echo "usage: $0 BUILD-FOLDER (e.g. build or build/san)" >&2
    exit 2
fi

root=$(cd "$(dirname "$0")/.." && pwd) || exit 2
case $1 in
/*) build=$1 ;;
*) build=$(pwd)/$1 ;;
esac
CC=${CC:-cc}
CXX=${CXX:-c++}
if [ -z "${LDSAN+set}" ]; then
    case $build in
    *san*) LDSAN="-fsanitize=address,undefined" ;;
    *) LDSAN= ;;
    esac
fi
shared=$build/libfiberfluid.so
static=$build/libfiberfluid.a
inc=$root/include

tmp=$(mktemp -d "${TMPDIR:-/tmp}/fbf-embed.XXXXXX") || exit 2
trap 'rm -rf "$tmp"' EXIT HUP INT TERM

passed=0
failed=0

pass() {
    passed=$((passed + 1))
    echo "PASS: $1"
}

# fail WHAT [FILE]: FILE holds the details, shown indented.
fail() {
    failed=$((failed + 1))
    echo "FAIL: $1"
    if [ -n "$2" ] && [ -s "$2" ]; then
        sed -n '1,40s/^/    /p' "$2"
    fi
}

# Global defined symbols of an nm listing that are not ours. Keeps only "address type name"
# lines (drops archive member headers "x.o:", blank lines and anything else nm prints).
# AddressSanitizer builds add a one-definition-rule indicator "__odr_asan.NAME" for each of our
# global variables (the solver table's rows): ours too when NAME is.
foreign_symbols() {
    awk 'NF == 3 && $1 ~ /^[0-9a-fA-F]+$/ && length($2) == 1 { print $3 }' "$1" |
        sed 's/@.*//' |
        grep -v -e '^fbf_' -e '^FBF_' -e '^__odr_asan\.fbf_' \
            -e '^_init$' -e '^_fini$' -e '^_edata$' -e '^_end$' -e '^__bss_start$' \
            -e '^__bss_start__$' -e '^__bss_end__$' -e '^_bss_end__$' -e '^__end__$' |
        sort -u
}

# run_program WHAT COMMAND...: passes when COMMAND exits with 0 (its output shown otherwise).
run_program() {
    what=$1
    shift
    "$@" > "$tmp/run.out" 2>&1
    rc=$?
    if [ "$rc" -eq 0 ]; then
        pass "$what"
    else
        echo "exit status $rc" >> "$tmp/run.out"
        fail "$what (run)" "$tmp/run.out"
    fi
}

# check_exports WHAT FILE NM-FLAGS...
check_exports() {
    what=$1
    file=$2
    shift 2
    out=$tmp/nm.out
    if [ ! -f "$file" ]; then
        echo "$file does not exist (build it with make lib)" > "$tmp/why"
        fail "$what" "$tmp/why"
        return
    fi
    if ! nm "$@" "$file" > "$out" 2> "$tmp/nm.err"; then
        fail "$what (nm failed)" "$tmp/nm.err"
        return
    fi
    foreign_symbols "$out" > "$tmp/foreign"
    total=$(awk 'NF == 3 && $3 ~ /^fbf_/' "$out" | wc -l | tr -d ' ')
    if [ -s "$tmp/foreign" ]; then
        fail "$what: symbols outside fbf_/FBF_" "$tmp/foreign"
    elif ! grep -q ' fbf_body_create$' "$out" || ! grep -q ' fbf_body_def_init$' "$out"; then
        echo "fbf_body_create or fbf_body_def_init missing: is this the library?" > "$tmp/why"
        fail "$what" "$tmp/why"
    else
        pass "$what ($total fbf_ symbols)"
    fi
}

# 1. Exported symbols.
check_exports "shared library exports only fbf_/FBF_ symbols" "$shared" -D --defined-only
check_exports "static library defines only fbf_/FBF_ global symbols" "$static" --defined-only -g

# 1b. The soname comes from the header's version: major.minor while the major version is 0.
version_part() { sed -n "s/^#define FBF_VERSION_$1 *\([0-9][0-9]*\).*/\1/p" "$inc/fiberfluid.h"; }
major=$(version_part MAJOR)
minor=$(version_part MINOR)
if [ "$major" = 0 ]; then want="libfiberfluid.so.0.$minor"; else want="libfiberfluid.so.$major"; fi
soname=$(objdump -p "$shared" 2>/dev/null | awk '$1 == "SONAME" { print $2 }')
if [ "$soname" = "$want" ]; then
    pass "soname $soname follows include/fiberfluid.h"
else
    echo "soname '$soname', header version $major.$minor wants '$want'" > "$tmp/soname"
    fail "soname follows include/fiberfluid.h" "$tmp/soname"
fi

# 2. The headers on their own, as C99 and C++11.
cflags="-std=c99 -Wall -Wextra -Wpedantic -Werror"
cxxflags="-std=c++11 -Wall -Wextra -Wpedantic -Werror"
for h in fiberfluid.h fiberfluid/paper.h; do
    printf '#include <%s>\n' "$h" > "$tmp/header.c"
    if $CC $cflags -I"$inc" -fsyntax-only "$tmp/header.c" > "$tmp/cc.err" 2>&1; then
        pass "include/$h compiles as C99 (-Wall -Wextra -Wpedantic -Werror)"
    else
        fail "include/$h compiles as C99 (-Wall -Wextra -Wpedantic -Werror)" "$tmp/cc.err"
    fi
    cp "$tmp/header.c" "$tmp/header.cpp"
    if $CXX $cxxflags -I"$inc" -fsyntax-only "$tmp/header.cpp" > "$tmp/cxx.err" 2>&1; then
        pass "include/$h compiles as C++11 (-Wall -Wextra -Wpedantic -Werror)"
    else
        fail "include/$h compiles as C++11 (-Wall -Wextra -Wpedantic -Werror)" "$tmp/cxx.err"
    fi
done

cat > "$tmp/host.cpp" << 'EOF'
// A C++ host: both headers, the static library.
#include <fiberfluid.h>
#include <fiberfluid/paper.h>

#include <cstdio>

int main()
{
    fbf_body_def def = fbf_default_body_def();
    fbf_mesh mesh;
    fbf_body *body = 0;
    char error[256];
    if (fbf_version() != FBF_VERSION_NUMBER) return 1;
    if (def.young[0] != 1.0 || def.mode != FBF_MODE_LINEAR || def.allocator != 0) return 2;
    if (fbf_mesh_octahedron(1.0, 0, &mesh) != FBF_OK) return 3;
    def.vertex_count = mesh.vertex_count;
    def.positions = mesh.positions;
    def.triangle_count = mesh.triangle_count;
    def.triangles = mesh.triangles;
    if (fbf_body_create_ex(&def, &body, error, sizeof error) != FBF_OK) {
        std::printf("%s\n", error);
        return 4;
    }
    fbf_body_destroy(body);
    fbf_mesh_free(&mesh);
    std::printf("ok %s\n", fbf_status_string(FBF_OK));
    return 0;
}
EOF
what="C++11 program with both headers links against libfiberfluid.a and runs"
if [ ! -f "$static" ]; then
    echo "$static does not exist" > "$tmp/why"
    fail "$what" "$tmp/why"
elif ! $CXX $cxxflags $LDSAN -I"$inc" -o "$tmp/host_cpp" "$tmp/host.cpp" "$static" ${FBF_LIBS:--lm} \
    > "$tmp/cxx.err" 2>&1; then
    fail "$what (build)" "$tmp/cxx.err"
else
    run_program "$what" "$tmp/host_cpp"
fi

# 3. A C program using only the public header, against the shared library.
cat > "$tmp/host.c" << 'EOF'
/* A C host: the public header only, the shared library. */
#include <fiberfluid.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(void)
{
    const double gravity[3] = {0, 0, -5};
    fbf_body_def def = fbf_default_body_def();
    fbf_mesh mesh;
    fbf_body *body = NULL;
    double *xyz;
    double moved = 0.0;
    char error[256];
    int i;
    if (fbf_version() != FBF_VERSION_NUMBER) return 1;
    if (fbf_mesh_icosphere(1, 1.0, NULL, &mesh) != FBF_OK) return 2;
    def.vertex_count = mesh.vertex_count;
    def.positions = mesh.positions;
    def.triangle_count = mesh.triangle_count;
    def.triangles = mesh.triangles;
    def.young[0] = def.young[1] = def.young[2] = 3.0;
    def.surface_tension = 3.0;
    if (fbf_body_create_ex(&def, &body, error, sizeof error) != FBF_OK) {
        printf("create: %s\n", error);
        return 3;
    }
    for (i = 0; i < mesh.vertex_count; i++)
        if (mesh.positions[3 * i + 2] >= 0.8 - 1e-9) fbf_body_fix(body, i, FBF_AXIS_ALL);
    if (fbf_body_set_acceleration(body, gravity) != FBF_OK || fbf_body_step(body, 2) != FBF_OK) {
        printf("step: %s\n", fbf_body_last_error(body));
        return 4;
    }
    xyz = malloc(3 * (size_t)mesh.vertex_count * sizeof *xyz);
    if (!xyz || fbf_body_get_positions(body, xyz) != FBF_OK) return 5;
    for (i = 0; i < 3 * mesh.vertex_count; i++)
        if (fabs(xyz[i] - mesh.positions[i]) > moved) moved = fabs(xyz[i] - mesh.positions[i]);
    if (!(moved > 1e-3) || !(fbf_body_volume(body) > 0.0)) return 6;
    printf("ok: moved %g, pressure %g\n", moved, fbf_body_pressure(body));
    free(xyz);
    fbf_body_destroy(body);
    fbf_mesh_free(&mesh);
    return 0;
}
EOF
what="C99 program with the public header links against libfiberfluid.so and runs"
if [ ! -f "$shared" ]; then
    echo "$shared does not exist" > "$tmp/why"
    fail "$what" "$tmp/why"
elif ! $CC $cflags $LDSAN -I"$inc" -o "$tmp/host_c" "$tmp/host.c" -L"$build" -lfiberfluid -lm \
    > "$tmp/cc.err" 2>&1; then
    fail "$what (build)" "$tmp/cc.err"
elif ! readelf -d "$tmp/host_c" 2> /dev/null | grep -q 'NEEDED.*libfiberfluid\.so'; then
    readelf -d "$tmp/host_c" > "$tmp/why" 2>&1
    fail "$what (not linked to the shared library)" "$tmp/why"
else
    run_program "$what" env "LD_LIBRARY_PATH=$build${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
        "$tmp/host_c"
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
