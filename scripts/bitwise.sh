#!/bin/sh
# scripts/bitwise.sh <rev>: is this tree bit for bit the library that revision <rev> was?
#
# Builds <rev>'s static library in a temporary git worktree (removed at the end), copies this
# tree's harness (tests/bitwise/bitwise.c, public API only: it need not exist in <rev>) into it,
# builds the harness there against <rev>'s header and library with this tree's flags, runs it,
# runs `make bitwise` here (the working tree as it is, uncommitted edits included), and compares
# the two outputs (build/bitwise/base.txt and build/bitwise/now.txt).
#
#   bitwise: N cases identical (base <rev> = <hash>)      exit 0
#   the first differing lines, the cases that differ      exit 1
#   a build or a run that failed                          exit 2
#
# Lines of the output that start with "~" (allocation counts of the failing-allocation cases,
# the library version) are left out of the comparison unless BITWISE_STRICT=1.
# BITWISE_JOBS: make -j for the builds (default 2). FBF_MESHES: the folder of liver2.obj
# (default ../shared/meshes beside the checkout). Usage: make bitwise-base REV=<rev>, or
# sh scripts/bitwise.sh HEAD (your uncommitted edits against the last commit).
set -eu

if [ $# -ne 1 ]; then
    echo "usage: sh scripts/bitwise.sh <git revision>" >&2
    exit 2
fi
rev=$1
root=$(git rev-parse --show-toplevel)
cd "$root"
base=$(git rev-parse --verify --quiet "$rev^{commit}") || {
    echo "bitwise: '$rev' is not a revision" >&2
    exit 2
}
jobs=${BITWISE_JOBS:-2}
meshes=${FBF_MESHES:-$(cd "$root/.." && pwd)/shared/meshes}
out="$root/build/bitwise"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/fbf-bitwise.XXXXXX")
tree="$tmp/tree"

cleanup() {
    git -C "$root" worktree remove --force "$tree" >/dev/null 2>&1 || true
    rm -rf "$tmp"
    git -C "$root" worktree prune >/dev/null 2>&1 || true
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# fail WHAT LOG: the end of the log and exit 2.
fail() {
    echo "bitwise: $1 failed; the end of its log:" >&2
    tail -n 30 "$2" >&2
    exit 2
}

echo "bitwise: base $rev = $(git rev-parse --short "$base") in a temporary worktree"
git worktree add --detach --quiet "$tree" "$base"
mkdir -p "$tree/tests/bitwise" "$out"
cp tests/bitwise/bitwise.c "$tree/tests/bitwise/bitwise.c"

make -C "$tree" -j"$jobs" --no-print-directory build/libfiberfluid.a >"$tmp/base-lib.log" 2>&1 ||
    fail "building $rev's library" "$tmp/base-lib.log"
make --no-print-directory BITWISE_SRC="$tree/tests/bitwise/bitwise.c" BITWISE_INC="$tree/include" \
    BITWISE_LIB="$tree/build/libfiberfluid.a" BITWISE_BIN="$tmp/fbf-bitwise-base" bitwise-bin \
    >"$tmp/base-harness.log" 2>&1 || fail "building the harness against $rev" "$tmp/base-harness.log"
FBF_MESHES="$meshes" OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 "$tmp/fbf-bitwise-base" \
    >"$out/base.txt" 2>"$tmp/base-run.log" || fail "running the harness against $rev" "$tmp/base-run.log"

make -j"$jobs" --no-print-directory FBF_MESHES="$meshes" bitwise >"$tmp/now.log" 2>&1 ||
    fail "make bitwise (this tree)" "$tmp/now.log"

# The compared forms: "~" lines out unless strict.
for side in base now; do
    if [ "${BITWISE_STRICT:-0}" = 1 ]; then cp "$out/$side.txt" "$tmp/$side.cmp"
    else grep -v '^~' "$out/$side.txt" >"$tmp/$side.cmp" || true; fi
done
cases=$(grep -c '^=== case ' "$tmp/now.cmp" || true)

if cmp -s "$tmp/base.cmp" "$tmp/now.cmp"; then
    echo "bitwise: $cases cases identical (base $rev = $(git rev-parse --short "$base"))"
    exit 0
fi

# Each line prefixed by its case, to name the cases that differ.
for side in base now; do
    awk '/^=== case /{name=$3} {print name "\t" $0}' "$tmp/$side.cmp" >"$tmp/$side.named"
done
diff "$tmp/base.named" "$tmp/now.named" | sed -n 's/^[<>] \([^	]*\)	.*/\1/p' | sort -u >"$tmp/cases" || true
line=$(cmp "$tmp/base.cmp" "$tmp/now.cmp" 2>/dev/null | sed -n 's/.* line \([0-9]*\).*/\1/p' || true)
first=$(head -n "${line:-1}" "$tmp/now.cmp" | grep '^=== case ' | tail -n 1 | cut -d' ' -f3 || true)
echo "bitwise: DIFFERENT from $rev: $(wc -l <"$tmp/cases" | tr -d ' ') of $cases cases differ," \
    "the first at line ${line:-?} of the compared output (case ${first:-none})"
echo "cases that differ:"
sed 's/^/  /' "$tmp/cases"
echo "--- first differing lines (< $rev, > this tree; full outputs in build/bitwise/base.txt and now.txt)"
diff "$tmp/base.cmp" "$tmp/now.cmp" | head -n 40 || true
exit 1
