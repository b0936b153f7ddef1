#!/bin/sh
# The command line `fiberfluid`: run, check, repair, their exit codes and files.
# Usage: tests/cli/run.sh BUILD-DIR MESHES-DIR (make test-cli). Needs python3 for the JSON.
build=${1:?usage: run.sh BUILD-DIR MESHES-DIR}
meshes=${2:?usage: run.sh BUILD-DIR MESHES-DIR}
bin=$build/fiberfluid
out=$build/tests/cli/out
failures=0
rm -rf "$out" && mkdir -p "$out" || exit 1

fail() { echo "test-cli: FAILED: $*"; failures=$((failures + 1)); }
pass() { echo "test-cli: ok: $*"; }

# expect CODE WHAT COMMAND...: the command exits with CODE (its output in $out/last.*)
expect() {
    code=$1 what=$2
    shift 2
    "$@" >"$out/last.out" 2>"$out/last.err"
    rc=$?
    if [ "$rc" = "$code" ]; then pass "$what (exit $rc)"; else
        fail "$what: exit $rc, expected $code"; sed 's/^/    /' "$out/last.err" | head -20; fi
}

# --- run: liver2 hung by its top under gravity ---
expect 0 "run liver2 --json" "$bin" run --mesh "$meshes/liver2.obj" --fix 'z>15.6' \
    --young 30 --surface-tension 3 --gravity 0,0,-10 --steps 10 --json --out "$out/liver2"
cp "$out/last.out" "$out/liver2.json"
if python3 - "$out/liver2.json" <<'EOF'
import json, os, sys
s = json.load(open(sys.argv[1]))
assert s["status"] == "ok" and s["exit_code"] == 0, s
assert s["steps"] == 10 and s["steps_done"] == 10 and s["increments"] == 10, s
assert s["vertices"] == 1170 and s["triangles"] == 2336 and s["fixed_vertices"] > 0
assert s["pressure"] < 0, s["pressure"]                 # hanging: the fluid pulls inward
assert abs(s["volume_ratio"] - 1) < 1e-10, s["volume_ratio"]
assert abs(s["volume"] / s["rest_volume"] - s["volume_ratio"]) < 1e-15
assert 0 < s["max_displacement"] < 1, s["max_displacement"]
assert s["reaction_total"][2] < 0 and s["tools"] == [] and s["time_seconds"] >= 0
for end in ("_010.obj", "_010.vtk", ".svg", "_pressure.svg"):
    assert any(f.endswith("liver2" + end) for f in s["files"]), (end, s["files"])
for f in s["files"]:
    assert os.path.getsize(f) > 0, f
EOF
then pass "run liver2: the JSON summary"; else fail "run liver2: the JSON summary"; fi

# --- the VTK it wrote against the same case through the API, bit for bit ---
expect 0 "vtk_check: the VTK equals the API's run" "$build/tests/cli/vtk_check" \
    "$out/liver2/liver2_010.vtk" "$meshes/liver2.obj"
cat "$out/last.out"

# --- run with two plates closing on liver2 (a mammography-like squeeze), every 5 steps ---
expect 0 "run liver2 between two plates" "$bin" run "$meshes/liver2.obj" --young 30 \
    --surface-tension 3 --fix 'nearest:0,0,15:xy' --tool 'plane:z=min' \
    --tool 'plane:z=max+0.01' --tool-move 0,0,-0.3 --steps 6 --every 3 --json \
    --out "$out/plates" --units mm --force-unit N
if python3 - "$out/last.out" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["status"] == "ok", s
lower, upper = s["tools"]
assert lower["shape"] == upper["shape"] == "plane"
assert upper["push"] > 0 and upper["active_vertices"] > 0, upper
assert lower["push"] > 0, lower
names = [f.rsplit("/", 1)[1] for f in s["files"]]
for f in ("liver2_000.vtk", "liver2_003.vtk", "liver2_006.vtk", "liver2_force.svg"):
    assert f in names, (f, names)
EOF
then pass "plates: both plates push, files every 3 steps"; else fail "plates: JSON"; fi

# --- the library refuses: exit 1 with the status and the message ---
expect 1 "a bad mesh path" "$bin" run --mesh "$out/no-such.obj" --fix all
grep -q "cannot load" "$out/last.err" && grep -q "could not be read\|no-such" "$out/last.err" &&
    pass "a bad mesh path: the message names it" || fail "a bad mesh path: message"
expect 1 "a soft liver diverges (Y = 1)" "$bin" run --mesh "$meshes/liver2.obj" \
    --fix 'z>15.6' --gravity 0,0,-10 --steps 1 --out "$out/soft"
grep -q "diverged" "$out/last.err" && pass "diverged: status and message printed" ||
    fail "diverged: no message"
expect 1 "a body nothing holds" "$bin" run --mesh "$meshes/ball.obj" --gravity 0,0,-1 \
    --out "$out/free" --json
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["status"]=="error" and s["exit_code"]==1 and s["message"], s' \
    "$out/last.out" && pass "refusal: JSON status error" || fail "refusal: JSON"

# --- usage errors: exit 2 with the usage ---
expect 2 "no command" "$bin"
expect 2 "unknown command" "$bin" fly
expect 2 "run without a mesh" "$bin" run --fix all
expect 2 "unknown option" "$bin" run --mesh "$meshes/liver2.obj" --flux 3
expect 2 "bad selection" "$bin" run --mesh "$meshes/liver2.obj" --fix 'w>3'
grep -q "usage:" "$out/last.err" && pass "usage printed" || fail "no usage printed"
expect 2 "a selection of no vertex" "$bin" run --mesh "$meshes/liver2.obj" --fix 'z>99' \
    --out "$out/none"
expect 2 "bad vector" "$bin" run --mesh "$meshes/liver2.obj" --gravity 0,0
expect 2 "bad tool" "$bin" run --mesh "$meshes/liver2.obj" --tool 'plane:z=1'
expect 2 "check without a file" "$bin" check
expect 0 "--help" "$bin" --help
expect 0 "--version" "$bin" --version
grep -q "^fiberfluid [0-9]*\.[0-9]*\.[0-9]*$" "$out/last.out" && pass "version line" ||
    fail "version line: $(cat "$out/last.out")"

# --- check and repair: liver.obj has 42 unused vertices ---
expect 1 "check liver.obj" "$bin" check "$meshes/liver.obj"
grep -q "42 unused vertices" "$out/last.out" && pass "check: 42 unused vertices" ||
    fail "check: $(cat "$out/last.out")"
[ "$(grep -c '^  [0-9]' "$out/last.out")" = 1 ] && pass "check: exactly one problem listed" ||
    fail "check: more problems listed than the unused vertices"
expect 0 "check liver2.obj (valid)" "$bin" check "$meshes/liver2.obj"
expect 0 "repair liver.obj" "$bin" repair "$meshes/liver.obj" "$out/liver-repaired.obj"
grep -q "181 -> 139 vertices" "$out/last.out" && pass "repair: 42 vertices dropped" ||
    fail "repair: $(cat "$out/last.out")"
expect 0 "check the repaired liver" "$bin" check "$out/liver-repaired.obj"
expect 1 "repair an open mesh says what is left" "$bin" repair "$meshes/stanford-bunny.obj" \
    "$out/bunny.obj"
grep -q "could not repair" "$out/last.out" && grep -q "boundary edges" "$out/last.out" &&
    pass "repair: holes reported" || fail "repair bunny: $(cat "$out/last.out")"

if [ "$failures" = 0 ]; then echo "test-cli: passed"; exit 0; fi
echo "test-cli: $failures FAILED"
exit 1
