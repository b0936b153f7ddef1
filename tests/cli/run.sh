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
    --young 30 --surface-tension 3 --gravity 0,0,-10 --steps 10 --json --out "$out/liver2" \
    --vtk-legacy --csv "$out/liver2/history.csv"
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
for end in ("_010.obj", "_010.vtp", "_010.vtk", ".pvd", ".svg", "_pressure.svg"):
    assert any(f.endswith("liver2" + end) for f in s["files"]), (end, s["files"])
for f in s["files"]:
    assert os.path.getsize(f) > 0, f
EOF
then pass "run liver2: the JSON summary"; else fail "run liver2: the JSON summary"; fi
# the inputs and the per-step history (the schema shared with Python's History, docs/cli.md)
if python3 - "$out/liver2.json" "$out/liver2/history.csv" "$out/liver2/liver2.pvd" <<'EOF'
import csv, json, math, sys, xml.etree.ElementTree as ET
s = json.load(open(sys.argv[1]))
i = s["inputs"]
assert i["mesh"].endswith("liver2.obj") and i["version"] == s["version"], i
assert i["material"]["young"] == [30, 30, 30] and i["material"]["surface_tension"] == 3, i
assert i["material"]["density"] == 1 and i["mode"] == "linear" and i["solver"] == "auto", i
assert i["stepping"] == "midpoint" and i["steps"] == 10 and i["increments"] == 1, i
assert i["gravity"] == [0, 0, -10] and i["fixes"] == ["z>15.6"] and i["tools"] == [], i
assert i["formats"] == ["vtp", "vtk"] and i["command"][:3] == ["fiberfluid", "run", "--mesh"], i
h = s["history"]
keys = ["step", "load", "pressure", "volume", "volume_ratio", "max_u"]
assert len(h) == 11 and all(list(r) == keys for r in h), (len(h), list(h[0]))
assert [r["step"] for r in h] == list(range(11)) and [r["load"] for r in h] == [k / 10 for k in range(11)]
assert h[0]["max_u"] == 0 and h[0]["pressure"] == 0 and h[0]["volume_ratio"] == 1, h[0]
assert all(abs(r["volume_ratio"] - 1) < 1e-10 for r in h), [r["volume_ratio"] for r in h]
assert all(r["volume"] / s["rest_volume"] == r["volume_ratio"] for r in h)
u = [r["max_u"] for r in h]
assert all(a < b for a, b in zip(u, u[1:])), u          # more gravity, more sag
assert all(r["pressure"] < 0 for r in h[1:]), [r["pressure"] for r in h]
last = h[-1]                                              # the summary is the last row
assert (last["pressure"], last["volume_ratio"], last["max_u"]) == \
    (s["pressure"], s["volume_ratio"], s["max_displacement"]), (last, s)
# the sag grows about in proportion to the load (within 1 %: the shape is updated each step)
assert all(abs(u[k] / u[10] - k / 10) < 0.01 for k in range(11)), [x / u[10] for x in u]
rows = list(csv.reader(open(sys.argv[2])))
assert rows[0] == keys, rows[0]
assert len(rows) == 12, len(rows)
for r, row in zip(h, rows[1:]):                           # the CSV is the JSON history
    assert int(row[0]) == r["step"] and [float(x) for x in row[1:]] == [r[k] for k in keys[1:]], row
sets = ET.parse(sys.argv[3]).getroot().findall("Collection/DataSet")
assert [(d.get("timestep"), d.get("part"), d.get("file")) for d in sets] == [("1", "0", "liver2_010.vtp")], \
    [d.attrib for d in sets]
EOF
then pass "run liver2: inputs, 11 history rows (volume kept, sag growing), the CSV equals it, the .pvd"
else fail "run liver2: inputs/history/csv/pvd"; fi

# --- the VTK it wrote against the same case through the API, bit for bit ---
expect 0 "vtk_check: the VTK and the --csv history equal the API's run" "$build/tests/cli/vtk_check" \
    "$out/liver2/liver2_010.vtk" "$meshes/liver2.obj" hang "$out/liver2/history.csv"
cat "$out/last.out"

# --- run with two plates closing on liver2 (a mammography-like squeeze), every 5 steps ---
expect 0 "run liver2 between two plates" "$bin" run "$meshes/liver2.obj" --young 30 \
    --surface-tension 3 --fix 'nearest:0,0,15:xy' --tool 'plane:z=min' \
    --tool 'plane:z=max+0.01' --tool-move 0,0,-0.3 --steps 6 --every 3 --json \
    --out "$out/plates" --units mm --force-unit N --format vtp,vtu,vtk --csv "$out/plates.csv"
if python3 - "$out/last.out" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["status"] == "ok", s
lower, upper = s["tools"]
assert lower["shape"] == upper["shape"] == "plane"
assert upper["push"] > 0 and upper["active_vertices"] > 0, upper
assert lower["push"] > 0, lower
names = [f.rsplit("/", 1)[1] for f in s["files"]]
for f in ("liver2_000.vtk", "liver2_003.vtp", "liver2_006.vtu", "liver2_force.svg",
          "liver2_tool0_003.vtp", "liver2_tool1_006.vtk", "liver2.pvd", "liver2_vtu.pvd"):
    assert f in names, (f, names)
EOF
then pass "plates: both plates push, files every 3 steps"; else fail "plates: JSON"; fi
if python3 - "$out/last.out" "$out/plates.csv" "$out/plates/liver2.pvd" <<'EOF'
import csv, json, sys, xml.etree.ElementTree as ET
s = json.load(open(sys.argv[1]))
h = s["history"]
tool = ["travel", "fx", "fy", "fz", "force", "area", "active"]
keys = ["step", "load", "pressure", "volume", "volume_ratio", "max_u"] + \
    ["tool%d_%s" % (t, k) for t in range(2) for k in tool]
assert len(h) == 7 and all(list(r) == keys for r in h), list(h[0])
assert s["inputs"]["units"] == {"length": "mm", "force": "N", "pressure": None}, s["inputs"]
assert [t["spec"] for t in s["inputs"]["tools"]] == ["plane:z=min", "plane:z=max+0.01"]
assert s["inputs"]["tools"][1]["move"] == [0, 0, -0.3], s["inputs"]["tools"]
f = [r["tool1_force"] for r in h]
assert f[0] == 0 and all(a < b for a, b in zip(f, f[1:])), f    # the squeeze: the force grows
assert all(abs(r["tool1_travel"] - 0.05 * r["step"]) < 1e-12 for r in h), [r["tool1_travel"] for r in h]
assert all(r["tool0_travel"] == 0 for r in h)
for r in h[1:]:   # no gravity, the fix holds x and y only: the plates' z forces balance
    assert r["tool1_fz"] > 0 > r["tool0_fz"], r
    assert abs(r["tool0_fz"] + r["tool1_fz"]) < 1e-9 * r["tool1_fz"], r
    assert abs(r["tool1_force"] - abs(r["tool1_fz"])) <= 1e-15 * r["tool1_force"], r
    assert r["tool1_active"] > 0 and r["tool1_area"] > 0 and abs(r["volume_ratio"] - 1) < 1e-10, r
assert h[-1]["tool1_fz"] == s["tools"][1]["force"][2] and h[-1]["tool1_area"] == s["tools"][1]["area"]
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == 7 and list(rows[0]) == keys, list(rows[0])
for r, row in zip(h, rows):
    for k in keys:
        assert (int if k == "step" or k.endswith("_active") else float)(row[k]) == r[k], (k, row[k], r[k])
sets = ET.parse(sys.argv[3]).getroot().findall("Collection/DataSet")
got = [(float(d.get("timestep")), int(d.get("part")), d.get("file")) for d in sets]
want = [(h[k]["tool1_travel"], p, "liver2%s_%03d.vtp" % (("", "_tool0", "_tool1")[p], k))
        for k in (0, 3, 6) for p in range(3)]
assert got == want, (got, want)
EOF
then pass "plates: 7 history rows, the force grows, plates balance, CSV = JSON, .pvd times = travel"
else fail "plates: history/csv/pvd"; fi
expect 0 "vtk_check plates: contact forces, reactions and the history equal the API's" \
    "$build/tests/cli/vtk_check" "$out/plates/liver2_006.vtk" "$meshes/liver2.obj" plates \
    "$out/plates.csv"
cat "$out/last.out"

# --- the issue's drag (fbf_body_grab): liver2 (y up, its lowest 5 % fixed) grabbed at its top
# vertex by a patch of two mean edge lengths, dragged sideways by 9 % of its height over 200
# steps while gravity comes on ---
set -- $(python3 - "$meshes/liver2.obj" <<'EOF'
import math, sys
V, F = [], []
for line in open(sys.argv[1]):
    s = line.split()
    if s and s[0] == "v": V.append([float(t) for t in s[1:4]])
    if s and s[0] == "f": F.append([int(t.split("/")[0]) - 1 for t in s[1:]])
top = max(range(len(V)), key=lambda i: V[i][1])
edges = [math.dist(V[f[i]], V[f[(i + 1) % 3]]) for f in F for i in range(3)]
height = max(v[1] for v in V) - min(v[1] for v in V)
print("%r,%r,%r,%r" % (*V[top], 2 * sum(edges) / len(edges)), "%r" % (0.09 * height), top)
EOF
)
grab=$1 drag=$2 top=$3
expect 0 "run liver2 dragged by a grab, 200 steps" "$bin" run --mesh "$meshes/liver2.obj" \
    --up y --fix bottom --young 30 --surface-tension 3 --gravity 0,-10,0 --cull-concave \
    --solver block --grab "$grab" --grab-move "$drag,0,0" --steps 200 --json --out "$out/grab" \
    --format vtk
if python3 - "$out/last.out" "$out/grab/liver2_200.vtk" "$drag" "$top" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
drag, top = float(sys.argv[3]), int(sys.argv[4])
assert s["status"] == "ok" and s["steps_done"] == 200, s
(g,) = s["grabs"]
assert g["falloff"] == "smooth" and g["vertices"] > 1 and g["displacement"] == [drag, 0, 0], g
assert g["force"][0] > 0, g                    # the grab pulls the body along the drag
lines = open(sys.argv[2]).read().split("\n")
at = lines.index("VECTORS displacement double") + 1
u = [float(v) for v in lines[at + top].split()]
at = lines.index("SCALARS fixed int 1") + 2
fixed = int(lines[at + top])
assert abs(u[0] - drag) < 1e-12 and abs(u[1]) < 1e-12 and abs(u[2]) < 1e-12, u  # weight 1
assert fixed == 7, fixed
EOF
then pass "grab: the top where prescribed, the grab's force in the JSON"; else fail "grab: JSON"; fi
expect 2 "--grab without a radius" "$bin" run --mesh "$meshes/liver2.obj" --grab 0,0,15
grep -q -- "--grab: '0,0,15' is not X,Y,Z,R" "$out/last.err" && pass "--grab: the message" ||
    fail "--grab: the message"
expect 2 "--grab with a radius <= 0" "$bin" run --mesh "$meshes/liver2.obj" --grab 0,0,15,-1
expect 2 "--grab with an unknown falloff" "$bin" run --mesh "$meshes/liver2.obj" \
    --grab 0,0,15,1,soft
expect 2 "--grab-move before a --grab" "$bin" run --mesh "$meshes/liver2.obj" --grab-move 1,0,0
expect 1 "a grab of no vertex" "$bin" run --mesh "$meshes/liver2.obj" --fix 'z>15.6' \
    --grab 9,9,9,0.1,rigid --out "$out/nograb"
grep -q "no vertex within radius" "$out/last.err" && pass "a grab of no vertex: the library's message" ||
    fail "a grab of no vertex: no message"

# --- pictures: the marks and force arrows after every face of a panel (none hidden) ---
if python3 - "$out/plates/liver2.svg" <<'EOF'
import sys
panels = open(sys.argv[1]).read().split("<g clip-path")[1:]
assert len(panels) == 2, len(panels)
for k, panel in enumerate(panels):
    lines = panel.split("\n")
    faces = [i for i, l in enumerate(lines) if l.startswith('<polygon fill="rgb(')]
    marks = [i for i, l in enumerate(lines)
             if '"#e7298a"' in l or '"#d62728"' in l or ('<rect' in l and 'fill="black"' in l)]
    assert faces and marks, (k, len(faces), len(marks))
    assert max(faces) < min(marks), ("panel", k, "a face drawn over a mark or arrow")
EOF
then pass "picture: marks and arrows drawn over all faces"; else fail "picture: arrows hidden"; fi
# the volume error is exactly 0 at step 0: drawn at the bottom of the log axis, with a note
grep -q 'class="zero"' "$out/plates/liver2_volume.svg" &&
    grep -q 'exactly 0: drawn at the bottom of the log axis' "$out/plates/liver2_volume.svg" &&
    pass "volume plot: zeros drawn at the axis and noted" || fail "volume plot: zeros vanish"

# --- the defaults (Y = 3, gamma = 3, rho = 1: the Python package's): the issue's command ---
expect 0 "the issue's command with the default material" "$bin" run --mesh "$meshes/liver2.obj" \
    --fix 'z>15.6' --gravity 0,0,-10 --steps 10 --out "$out/issue/"
"$bin" run --help | grep -q "^  --young .*\[3\]$" && "$bin" run --help |
    grep -q "^  --surface-tension .*\[3\]$" && "$bin" run --help | grep -q "^  --density .*\[1\]$" &&
    pass "--help shows the defaults 3, 3, 1" || fail "--help: defaults not shown"

# --- the library refuses: exit 1 with the status and the message ---
expect 1 "a bad mesh path" "$bin" run --mesh "$out/no-such.obj" --fix all
grep -q "cannot load" "$out/last.err" && grep -q "could not be read\|no-such" "$out/last.err" &&
    pass "a bad mesh path: the message names it" || fail "a bad mesh path: message"
expect 1 "a soft liver diverges (Y = 1, gamma = 0)" "$bin" run --mesh "$meshes/liver2.obj" \
    --fix 'z>15.6' --gravity 0,0,-10 --steps 1 --young 1 --surface-tension 0 --out "$out/soft"
grep -q "diverged" "$out/last.err" && pass "diverged: status and message printed" ||
    fail "diverged: no message"
grep -q "^fiberfluid run: hint: try more --increments, .*--tolerance.*--mode nonlinear.*--young" \
    "$out/last.err" && pass "diverged: a hint in the command line's terms" ||
    fail "diverged: no hint: $(cat "$out/last.err")"
expect 1 "a body nothing holds" "$bin" run --mesh "$meshes/ball.obj" --gravity 0,0,-1 \
    --out "$out/free" --json
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["status"]=="error" and s["exit_code"]==1 and s["message"], s' \
    "$out/last.out" && pass "refusal: JSON status error" || fail "refusal: JSON"

# --- usage errors: exit 2, one line and "see fiberfluid --help" ---
expect 2 "no command" "$bin"
expect 2 "unknown command" "$bin" fly
expect 2 "run without a mesh" "$bin" run --fix all
expect 2 "unknown option" "$bin" run --mesh "$meshes/liver2.obj" --flux 3
expect 2 "bad selection" "$bin" run --mesh "$meshes/liver2.obj" --fix 'w>3'
grep -q "^fiberfluid run: --fix: bad selection term 'w>3'" "$out/last.err" &&
    pass "bad selection: the option named" || fail "bad selection: $(cat "$out/last.err")"
expect 2 "a bad number" "$bin" run --mesh "$meshes/liver2.obj" --young abc
if [ "$(cat "$out/last.err")" = "fiberfluid run: --young: 'abc' is not a number > 0 (Y or YX,YY,YZ)
see fiberfluid run --help" ]; then pass "usage error: one line and see --help"
else fail "usage error: not one line: $(head -5 "$out/last.err")"; fi
expect 2 "a selection of no vertex" "$bin" run --mesh "$meshes/liver2.obj" --fix 'z>99' \
    --out "$out/none"
[ "$(cat "$out/last.err")" = "fiberfluid run: --fix 'z>99' selects no vertex
see fiberfluid run --help" ] && pass "a selection of no vertex: one line" ||
    fail "a selection of no vertex: $(cat "$out/last.err")"
for cmd in check run repair; do
    if [ "$cmd" = repair ]; then set -- /dev/zero "$out/zero.obj"; else set -- /dev/zero; fi
    [ "$cmd" = run ] && set -- --mesh /dev/zero --fix all
    expect 1 "$cmd /dev/zero ends (a line past FBF_OBJ_MAX_LINE)" timeout 20 "$bin" "$cmd" "$@"
done
# a FIFO fed valid lines forever: each command ends with the loader's error (the vertex limit),
# reading it once (a second, lenient reading would wait for a writer that is gone)
fifo=$out/endless.obj
if mkfifo "$fifo"; then
    for cmd in check run repair; do
        if [ "$cmd" = repair ]; then set -- "$fifo" "$out/endless-repaired.obj"; else set -- "$fifo"; fi
        [ "$cmd" = run ] && set -- --mesh "$fifo" --fix all --out "$out/endless"
        yes 'v 0 0 0' >"$fifo" 2>/dev/null &
        writer=$!
        expect 1 "$cmd on a FIFO of endless 'v 0 0 0' lines ends" timeout 60 "$bin" "$cmd" "$@"
        kill "$writer" 2>/dev/null
        wait "$writer" 2>/dev/null
        grep -q "line 16777217: more than 16777216 vertices (FBF_OBJ_MAX_VERTICES)" "$out/last.err" &&
            pass "$cmd on an endless FIFO: the limit and the line named" ||
            fail "$cmd on an endless FIFO: $(cat "$out/last.err")"
    done
    rm -f "$fifo"
else
    fail "mkfifo $fifo"
fi
expect 2 "--out \"\" (it would write into /)" "$bin" run --mesh "$meshes/ball.obj" --out ""
expect 2 "--name with .. (outside --out)" "$bin" run --mesh "$meshes/ball.obj" --name ../x \
    --out "$out/name"
grep -q "without '/'" "$out/last.err" && pass "--name: the message says why" \
    || fail "--name message: $(cat "$out/last.err")"
expect 2 "--name with a separator" "$bin" run --mesh "$meshes/ball.obj" --name a/b --out "$out/name"
[ ! -e "$out/x_000.obj" ] && [ ! -e "$out/name" ] && pass "--name refused: nothing written" \
    || fail "--name refused but files were written"
expect 2 "bad vector" "$bin" run --mesh "$meshes/liver2.obj" --gravity 0,0
expect 2 "bad tool" "$bin" run --mesh "$meshes/liver2.obj" --tool 'plane:z=1'
expect 2 "check without a file" "$bin" check
[ "$(wc -l <"$out/last.err")" = 2 ] && ! grep -q "usage:" "$out/last.err" &&
    pass "check usage error: two lines, no help text" || fail "check usage: $(cat "$out/last.err")"
expect 0 "--help" "$bin" --help
expect 0 "--version" "$bin" --version
grep -q "^fiberfluid [0-9]*\.[0-9]*\.[0-9]*$" "$out/last.out" && pass "version line" ||
    fail "version line: $(cat "$out/last.out")"

# --- check and repair: liver.obj has 42 unused vertices ---
expect 1 "check liver.obj" "$bin" check "$meshes/liver.obj"
grep -q "42 unused vertices" "$out/last.out" && pass "check: 42 unused vertices" ||
    fail "check: $(cat "$out/last.out")"
[ "$(sed -n '/^problems:/,/^warnings/p' "$out/last.out" | grep -c '^  [0-9]')" = 1 ] &&
    pass "check: exactly one problem listed" ||
    fail "check: more problems listed than the unused vertices: $(cat "$out/last.out")"
grep -q "^warnings (0-based indices; not problems" "$out/last.out" &&
    grep -q "^  2 sliver triangles (radius ratio 2r/R below 0.1); the worst: triangle 270," \
        "$out/last.out" && pass "check liver.obj: its slivers are warnings, after the problem" ||
    fail "check liver.obj warnings: $(cat "$out/last.out")"
expect 0 "check liver2.obj (valid)" "$bin" check "$meshes/liver2.obj"
expect 0 "repair liver.obj" "$bin" repair "$meshes/liver.obj" "$out/liver-repaired.obj"
grep -q "181 -> 139 vertices" "$out/last.out" && grep -q "42 unused vertices dropped" \
    "$out/last.out" && pass "repair: 42 vertices dropped" || fail "repair: $(cat "$out/last.out")"
expect 0 "check the repaired liver" "$bin" check "$out/liver-repaired.obj"
expect 1 "repair an open mesh says what is left" "$bin" repair "$meshes/stanford-bunny.obj" \
    "$out/bunny.obj"
grep -q "could not repair" "$out/last.out" && grep -q "boundary edges" "$out/last.out" &&
    pass "repair: holes reported" || fail "repair bunny: $(cat "$out/last.out")"

# --- slivers, creases and fold-backs: warnings, with the worst triangle and edge (0-based) ---
expect 0 "check liver-smooth.obj: valid, with warnings" "$bin" check \
    "$meshes/liver-smooth.obj"
for line in "valid: no problems" \
    "warnings (0-based indices; not problems: a body accepts them, a step may find them hard):" \
    "  10 sliver triangles (radius ratio 2r/R below 0.1); the worst: triangle 1957, radius ratio 0.00293, area 0.0015 (median 0.0158)" \
    "  27 crease edges (normals more than 60 degrees apart); the worst: edge 59-1535 (triangles 94 and 1957), 152.1 degrees" \
    "  3 fold-backs (normals more than 120 degrees apart: near-folded at rest; counted in the creases)"; do
    grep -qxF "$line" "$out/last.out" && pass "check liver-smooth: '$line'" ||
        fail "check liver-smooth: no line '$line' in: $(cat "$out/last.out")"
done
expect 0 "check --json liver-smooth.obj" "$bin" check --json "$meshes/liver-smooth.obj"
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); w=s["warnings"]; assert s["valid"] == 1 and w["slivers"] == 10 and w["worst_triangle"] == 1957 and 0.0029 < w["worst_radius_ratio"] < 0.003 and w["creases"] == 27 and w["fold_backs"] == 3 and w["worst_edge"] == [59, 1535] and w["worst_edge_triangles"] == [94, 1957] and 152 < w["worst_edge_angle"] < 152.2 and w["measured_triangles"] == 4384 and "1957" in w["message"], s' \
    "$out/last.out" && pass "check --json: the warnings object" ||
    fail "check --json warnings: $(cat "$out/last.out")"
expect 0 "check ball.obj: no warnings" "$bin" check "$meshes/ball.obj"
[ "$(cat "$out/last.out")" = "$meshes/ball.obj: 242 vertices, 480 triangles, 1 component, volume 4.04274
valid: no problems" ] && pass "check ball.obj: two lines, no warning" ||
    fail "check ball.obj: $(cat "$out/last.out")"
expect 0 "check --json ball.obj" "$bin" check --json "$meshes/ball.obj"
python3 -c 'import json,sys; w=json.load(open(sys.argv[1]))["warnings"]; assert w["slivers"] == w["creases"] == w["fold_backs"] == 0 and w["message"] == "" and w["worst_radius_ratio"] > 0.5, w' \
    "$out/last.out" && pass "check --json ball.obj: no warnings" || fail "ball.obj JSON: $(cat "$out/last.out")"
expect 0 "check fandisk.obj: a CAD part's creases, no sliver" "$bin" check "$meshes/fandisk.obj"
grep -q "^  700 crease edges" "$out/last.out" && ! grep -q "sliver\|fold-back" "$out/last.out" &&
    pass "check fandisk: 700 creases only" || fail "check fandisk: $(cat "$out/last.out")"
expect 0 "repair liver-smooth.obj leaves the slivers and creases" "$bin" repair \
    "$meshes/liver-smooth.obj" "$out/liver-smooth-repaired.obj"
grep -q "4384 -> 4384 triangles; nothing to change" "$out/last.out" &&
    grep -qxF "left as they are (warnings, not problems: a repair does not change them):" \
        "$out/last.out" && grep -q "^  10 sliver triangles .* triangle 1957," "$out/last.out" &&
    grep -q "^  27 crease edges .* edge 59-1535" "$out/last.out" &&
    pass "repair liver-smooth: nothing dropped, the warnings said to be left" ||
    fail "repair liver-smooth: $(cat "$out/last.out")"

# --- check on a file the OBJ loader refuses: read leniently, every problem counted ---
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 nan\nf 1 2 3\nf 1 2 9\nf 1 1 2\n' >"$out/bad.obj"
expect 1 "check a file the loader refuses (NaN, index 9, 1 1 2)" "$bin" check "$out/bad.obj"
for line in "1 vertex with a non-finite coordinate" "1 triangle naming a vertex out of range" \
    "1 triangle naming one vertex twice" "1 unused vertex$" "the OBJ loader refuses"; do
    grep -q "$line" "$out/last.out" && pass "check lenient: '$line'" ||
        fail "check lenient: no '$line' in: $(cat "$out/last.out")"
done
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nf 2 4 3\nf 1 2\nf 0 1 2\nf -4 -2 -3\n' \
    >"$out/faces.obj"
expect 1 "check short faces and index 0" "$bin" check --json "$out/faces.obj"
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["valid"] == 0 and s["short_faces"] == 1 and s["zero_indices"] == 1 and s["bad_indices"] == 1 and s["duplicate_triangles"] == 2 and s["loader"] != "ok", s' \
    "$out/last.out" && pass "check --json: short face, index 0, duplicates" ||
    fail "check --json lenient: $(cat "$out/last.out")"
expect 1 "check a missing file" "$bin" check "$out/no-such.obj"
grep -q "cannot load .*no-such.obj" "$out/last.err" && pass "missing file: message" ||
    fail "missing file: $(cat "$out/last.err")"
printf 'v 0 0 0\n\000\001\002 garbage\nf 1 2 3\n' >"$out/garbage.obj"
expect 1 "check a binary file" "$bin" check "$out/garbage.obj"
grep -q "cannot load" "$out/last.err" && [ ! -s "$out/last.out" ] &&
    pass "binary file: an error, no report" || fail "binary file: $(cat "$out/last.err")"
# --- repair reports every triangle it drops, in good grammar ---
expect 1 "repair the refused file (its NaN vertex unused: dropped)" "$bin" repair "$out/bad.obj" \
    "$out/bad-repaired.obj"
for line in "1 triangle naming a vertex out of range dropped" \
    "1 triangle naming one vertex twice dropped" "1 unused vertex dropped" "could not repair"; do
    grep -q "$line" "$out/last.out" && pass "repair: '$line'" ||
        fail "repair: no '$line' in: $(cat "$out/last.out")"
done
expect 0 "repair duplicates, index 0 (a valid tetrahedron left)" "$bin" repair \
    "$out/faces.obj" "$out/faces-repaired.obj"
grep -q "7 -> 4 triangles; 1 triangle naming a vertex out of range dropped; 2 duplicate triangles dropped" \
    "$out/last.out" && pass "repair: 1 out of range, 2 duplicates dropped" ||
    fail "repair duplicates: $(cat "$out/last.out")"

# --- the model: --model fibers|elastic, --modulus E, --poisson NU ---
"$bin" run --help | grep -q "^  --model fibers|elastic .*\[fibers\]$" && "$bin" run --help |
    grep -q "^  --modulus E .*\[1\]$" && "$bin" run --help | grep -q "^  --poisson NU .*\[0.5\]$" &&
    pass "--help shows --model, --modulus, --poisson" || fail "--help: the model's options"
expect 2 "--model of no model" "$bin" run --mesh "$meshes/ball.obj" --model solid
grep -q "^fiberfluid run: --model: 'solid' is not fibers or elastic$" "$out/last.err" &&
    pass "--model solid: the message" || fail "--model solid: $(cat "$out/last.err")"
expect 2 "--modulus <= 0" "$bin" run --mesh "$meshes/ball.obj" --model elastic --modulus -3
grep -q "^fiberfluid run: --modulus: '-3' is not a number > 0" "$out/last.err" &&
    pass "--modulus -3: the message" || fail "--modulus -3: $(cat "$out/last.err")"
expect 2 "--poisson not a number" "$bin" run --mesh "$meshes/ball.obj" --poisson half
expect 1 "--poisson 0.3: the library refuses" "$bin" run --mesh "$meshes/ball.obj" --fix top \
    --model elastic --modulus 3.25 --poisson 0.3 --out "$out/poisson"
grep -q "poisson_ratio = 0.3: the elastic model takes 0.5 only" "$out/last.err" &&
    pass "--poisson 0.3: the library's message" || fail "--poisson 0.3: $(cat "$out/last.err")"
expect 1 "--model elastic --mode nonlinear: the library refuses" "$bin" run \
    --mesh "$meshes/ball.obj" --fix top --model elastic --mode nonlinear --out "$out/elastic-nl"
grep -q "FBF_MODE_LINEAR" "$out/last.err" && pass "elastic nonlinear: the library's message" ||
    fail "elastic nonlinear: $(cat "$out/last.err")"
# --model fibers is the default: the same VTK, bit for bit (every number %.17g)
for m in default fibers; do
    set -- run --mesh "$meshes/ball.obj" --fix top --gravity 0,0,-1 --steps 2 --no-svg --no-obj \
        --json --out "$out/model-$m"
    [ "$m" = fibers ] && set -- "$@" --model fibers --modulus 7 --poisson 0.2
    expect 0 "ball hung, model $m" "$bin" "$@"
    cp "$out/last.out" "$out/model-$m.json"
done
cmp -s "$out/model-default/ball_002.vtp" "$out/model-fibers/ball_002.vtp" &&
    grep -q '"model": *"fibers"' "$out/model-fibers.json" &&
    pass "--model fibers: the default's VTK (--modulus, --poisson not read)" ||
    fail "--model fibers differs from the default"
# the elastic model, once the library has it: it runs, and is not the fibers' answer
"$bin" run --mesh "$meshes/ball.obj" --fix top --gravity 0,0,-1 --steps 2 --no-svg --no-obj \
    --json --model elastic --modulus 3 --out "$out/model-elastic" >"$out/last.out" 2>"$out/last.err"
rc=$?
if [ "$rc" = 1 ] && grep -q "not in this build" "$out/last.err"; then
    echo "test-cli: skipped: --model elastic (the library refuses it: not in this build yet)"
elif [ "$rc" = 0 ] && python3 - "$out/last.out" "$out/model-default.json" <<'EOF'
import json, sys
e, f = (json.load(open(p)) for p in sys.argv[1:3])
assert e["status"] == "ok" and e["model"] == "elastic" and f["model"] == "fibers", (e, f)
assert 0 < e["max_displacement"] != f["max_displacement"], (e["max_displacement"], f["max_displacement"])
assert abs(e["volume_ratio"] - 1) < 1e-9, e["volume_ratio"]
EOF
then pass "--model elastic --modulus 3: runs, its own answer, the volume kept"
else fail "--model elastic: exit $rc: $(head -3 "$out/last.err")"; fi

# --- the help of each command: its own usage and examples (the run examples run as printed) ---
for cmd in run check repair; do
    expect 0 "$cmd --help" "$bin" "$cmd" --help
    cp "$out/last.out" "$out/help-$cmd.txt"
    grep -q "^usage: fiberfluid $cmd " "$out/help-$cmd.txt" && grep -q "^Example" "$out/help-$cmd.txt" &&
        pass "$cmd --help: its usage line and an example" || fail "$cmd --help: $(head -3 "$out/help-$cmd.txt")"
    "$bin" help "$cmd" | cmp -s - "$out/help-$cmd.txt" && pass "help $cmd = $cmd --help" ||
        fail "help $cmd differs from $cmd --help"
done
"$bin" --help >"$out/help-top.txt"
for a in run check repair top; do for b in run check repair top; do
    [ "$a" \< "$b" ] && cmp -s "$out/help-$a.txt" "$out/help-$b.txt" && fail "help: $a and $b print the same page"
done; done
grep -q "fiberfluid run --help" "$out/help-top.txt" && ! grep -q -- "--surface-tension" "$out/help-top.txt" &&
    pass "--help: the overview, pointing to each command's --help" || fail "--help: $(cat "$out/help-top.txt")"
for what in "hang" "squeeze" "probe"; do
    grep -q "^  $what " "$out/help-run.txt" && pass "run --help: a '$what' example" ||
        fail "run --help: no '$what' example"
done
# the examples as printed, liver2.obj and out/ replaced by this test's paths
mkdir -p "$out/help"
sed -n '/^Examples:/,$p' "$out/help-run.txt" | sed -n '/^    fiberfluid\|^        /p' |
    sed "s#^    fiberfluid#\"\$bin\"#; s#liver2.obj#$meshes/liver2.obj#; s#out/#$out/help/#g" \
        >"$out/help/examples.sh"
expect 0 "run --help: its three examples run as printed" env bin="$bin" sh -e "$out/help/examples.sh"
if python3 - "$out/help" <<'EOF'
import csv, json, sys
d = sys.argv[1]
hang = list(csv.DictReader(open(d + "/hang.csv")))
assert len(hang) == 11 and float(hang[-1]["max_u"]) > 0, hang[-1]
squeeze, probe = (json.load(open("%s/%s.json" % (d, n))) for n in ("squeeze", "probe"))
assert squeeze["tools"][1]["push"] > 0 and len(squeeze["history"]) == 7, squeeze["tools"]
f = [r["tool0_force"] for r in probe["history"]]
assert f[0] == 0 and all(a < b for a, b in zip(f, f[1:])), f   # the probe pushes harder as it goes in
assert probe["history"][-1]["tool0_active"] > 0 and probe["history"][-1]["tool0_fy"] < 0
EOF
then pass "run --help examples: the hang's CSV, the squeeze's and the probe's growing forces"
else fail "run --help examples: their results"; fi

# --- "did you mean" for unknown options and commands ---
expect 2 "run --yung" "$bin" run --mesh "$meshes/liver2.obj" --yung 30
[ "$(cat "$out/last.err")" = "fiberfluid run: unknown option '--yung'; did you mean --young?
see fiberfluid run --help" ] && pass "--yung: did you mean --young?" || fail "--yung: $(cat "$out/last.err")"
expect 2 "run --surface-tenson=3" "$bin" run --mesh "$meshes/liver2.obj" --surface-tenson=3
grep -q "did you mean --surface-tension?" "$out/last.err" && pass "--surface-tenson: did you mean" ||
    fail "--surface-tenson: $(cat "$out/last.err")"
expect 2 "run --frobnicate" "$bin" run --mesh "$meshes/liver2.obj" --frobnicate
! grep -q "did you mean" "$out/last.err" && pass "--frobnicate: no far-fetched guess" ||
    fail "--frobnicate: $(cat "$out/last.err")"
expect 2 "check --jsn" "$bin" check --jsn "$meshes/ball.obj"
grep -q "did you mean --json?" "$out/last.err" && pass "check --jsn: did you mean --json?" ||
    fail "check --jsn: $(cat "$out/last.err")"
expect 2 "fiberfluid rn" "$bin" rn
grep -q "unknown command 'rn'; did you mean run?" "$out/last.err" && pass "rn: did you mean run?" ||
    fail "rn: $(cat "$out/last.err")"

# --- run on a mesh the library refuses: try fiberfluid repair ---
expect 1 "run on liver.obj (42 unused vertices)" "$bin" run --mesh "$meshes/liver.obj" --fix top \
    --out "$out/refused"
grep -q "^fiberfluid run: hint: .*fiberfluid check .*liver.obj.*fiberfluid repair .*liver.obj" \
    "$out/last.err" && pass "a refused mesh: the hint names check and repair" ||
    fail "a refused mesh: $(cat "$out/last.err")"
expect 1 "run on a file the OBJ loader refuses (NaN)" "$bin" run --mesh "$out/bad.obj" --json \
    --out "$out/refused"
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["status"]=="error" and "fiberfluid repair" in s["hint"] and s["history"]==[] and s["inputs"]["mesh"].endswith("bad.obj"), s' \
    "$out/last.out" && pass "a refused file: the hint in the JSON, the inputs, an empty history" ||
    fail "a refused file JSON: $(cat "$out/last.out")"
expect 1 "run on a missing file" "$bin" run --mesh "$out/no-such.obj" --fix all
! grep -q "hint" "$out/last.err" && pass "a missing file: no repair hint" || fail "missing: $(cat "$out/last.err")"

# --- names XML must escape: & < > " ' in attributes, "--" and a last "-" in comments ---
xname='a--b&c"d<e>'"'"'f\g-'   # a mesh file named a--b&c"d<e>'f\g-.obj
mkdir -p "$out/xml" && cp "$meshes/ball.obj" "$out/xml/$xname.obj" || fail "copy $xname.obj"
expect 0 "run on a mesh named $xname.obj, all three formats and a tool" "$bin" run \
    --mesh "$out/xml/$xname.obj" --fix bottom --gravity 0,0,-1 --steps 2 --every 1 \
    --tool 'sphere:center=1.35,0,0,radius=0.3,move=-0.1,0,0' --format vtp,vtu,vtk --json \
    --out "$out/xml/run" --csv "$out/xml/run/h.csv"
cp "$out/last.out" "$out/xml/run.json"
expect 0 "run with --name 'x--y&<\"'\''-'" "$bin" run --mesh "$meshes/ball.obj" --fix bottom \
    --name "x--y&<\"'-" --steps 1 --format vtu,vtp --out "$out/xml/named" --json
cp "$out/last.out" "$out/xml/named.json"
if python3 - "$out/xml" "$xname" <<'EOF'
import glob, json, os, sys, xml.etree.ElementTree as ET
d, name = sys.argv[1:3]
for run, base in (("run", name), ("named", "x--y&<\"'-")):
    s = json.load(open("%s/%s.json" % (d, run)))             # the JSON escapes it too
    assert s["status"] == "ok" and s["files"], s
    files = [f for f in s["files"] if f.endswith((".vtp", ".vtu", ".pvd", ".svg"))]
    assert all(os.path.basename(f).startswith(base) for f in s["files"] if not f.endswith(".csv")), s["files"]
    assert len(files) >= 6 and all(os.path.exists(f) for f in s["files"]), s["files"]
    for f in files:                                           # well-formed, every one
        ET.parse(f)
    for f in [f for f in files if not f.endswith(".svg")]:
        text = open(f).read()                                 # the comment: "--" spaced out
        comment = text[text.index("<!--") + 4:text.index("-->")]
        assert "--" not in comment and not comment.endswith("-"), comment
        assert base.replace("--", "- -") in comment, (comment, base)
    for p in glob.glob(glob.escape(d + "/" + run) + "/*.pvd"):  # file= names the real file
        sets = ET.parse(p).getroot().findall("Collection/DataSet")
        assert sets and all(x.get("file").startswith(base) for x in sets), [x.attrib for x in sets]
        assert all(os.path.exists(os.path.join(os.path.dirname(p), x.get("file"))) for x in sets), p
    legacy = glob.glob(glob.escape(d + "/" + run) + "/*_002.vtk")
    for f in legacy:                                          # the legacy title: the name as it is
        assert open(f).read().split("\n")[1].startswith("fiberfluid ") and base in open(f).read(), f
    assert run != "run" or len(legacy) == 2, legacy
EOF
then pass "names with -- & < > \" ' \\: every .vtp/.vtu/.pvd/.svg parses, comments safe, file= the real file"
else fail "names with XML specials"; fi
for bad in "$(printf 'a\001b')" "$(printf 'a\377b')" "$(printf 'a\nb')"; do
    expect 2 "--name with a control character or not UTF-8" "$bin" run --mesh "$meshes/ball.obj" \
        --fix bottom --name "$bad" --out "$out/xml/bad"
    grep -q "the name has a control character or is not UTF-8" "$out/last.err" &&
        [ ! -e "$out/xml/bad" ] && pass "a name XML cannot hold: refused, nothing written" ||
        fail "a name XML cannot hold: $(cat "$out/last.err")"
done

# a folder whose name is not UTF-8 (Latin-1 e-acute): the JSON stays UTF-8, the byte as \udce9
latin=$out/xml/$(printf 'caf\351')
expect 0 "run into a folder named caf\\351 (not UTF-8), --json" "$bin" run --mesh "$meshes/ball.obj" \
    --fix bottom --steps 1 --no-svg --json --out "$latin"
python3 -c 'import json,os,sys; s=json.loads(open(sys.argv[1],"rb").read().decode("utf-8")); assert s["status"]=="ok" and s["inputs"]["out"].endswith("caf\udce9") and all(os.path.exists(os.fsencode(f)) for f in s["files"]) and len(s["files"])==3, s["files"]' \
    "$out/last.out" && pass "a path that is not UTF-8: valid JSON, the byte as Python's surrogateescape" ||
    fail "a path not UTF-8 in the JSON: $(head -c 300 "$out/last.out")"

# --- paths are never cut: a long --out and --name work whole, too long ones are refused (the
# paths here, about 1300 bytes, were cut at 1199 before: the .vtp overwrote the .obj) ---
long=$out/long
for i in 1 2 3 4 5 6 7; do long=$long/$(printf 'd%.0s' $(seq 150)); done    # about 1100 bytes
lname=$(printf 'n%.0s' $(seq 200))
expect 0 "run with a $(printf %s "$long" | wc -c)-byte --out and a 200-byte --name" "$bin" run \
    --mesh "$meshes/ball.obj" --name "$lname" --fix bottom --steps 1 --no-svg --json \
    --tool 'plane:z=min' --format vtp,vtk --out "$long"
if python3 - "$out/last.out" "$long" "$lname" <<'EOF'
import json, os, sys
s, d, n = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3]
want = [n + e for e in ("_001.obj", "_001.vtp", "_001.vtk", "_tool0_001.vtp", "_tool0_001.vtk", ".pvd")]
assert s["status"] == "ok" and sorted(s["files"]) == sorted(d + "/" + w for w in want), s["files"]
assert sorted(os.listdir(d)) == sorted(want), os.listdir(d)      # nothing under a cut name
assert open(d + "/" + n + "_001.obj").read(2) != "<?" and open(d + "/" + n + "_001.vtp").read(5) == "<?xml"
title = open(d + "/" + n + "_tool0_001.vtk").read().split("\n")[1]
assert len(title) <= 256 and n in title, len(title)                # the legacy title's limit
EOF
then pass "long paths: every file under its whole name, the JSON lists them"; else fail "long paths"; fi
expect 2 "a 245-byte --name (its files' names over 255 bytes)" "$bin" run --mesh "$meshes/ball.obj" \
    --name "$(printf 'n%.0s' $(seq 245))" --fix bottom --tool 'plane:z=min' --out "$out/long2"
grep -q "^fiberfluid run: --name 'n*\.\.\.n*': the name is too long (245 bytes): its files' names would be 259 bytes, more than 255$" \
    "$out/last.err" && [ ! -e "$out/long2" ] &&
    pass "a too long --name: exit 2, the name and the lengths, nothing written" ||
    fail "a too long --name: $(cat "$out/last.err")"
expect 0 "a 240-byte --name without tools (its files' names fit)" "$bin" run \
    --mesh "$meshes/ball.obj" --name "$(printf 'n%.0s' $(seq 240))" --fix bottom --steps 1 \
    --no-obj --no-svg --format vtp,vtk --out "$out/long240"
title=$(sed -n 2p "$out/long240/$(printf 'n%.0s' $(seq 240))_001.vtk")
[ "${#title}" -le 256 ] && [ "${#title}" -ge 250 ] && case $title in "fiberfluid "*) true;; *) false;; esac &&
    pass "the legacy title is cut to the format's 256 characters (${#title})" ||
    fail "the legacy title: ${#title} characters: $title"
toolong=$long
for i in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21; do toolong=$toolong/$(printf 'e%.0s' $(seq 150)); done
expect 2 "an --out of $(printf %s "$toolong" | wc -c) bytes (the paths over 4095)" "$bin" run \
    --mesh "$meshes/ball.obj" --fix bottom --out "$toolong" --json
grep -q "^fiberfluid run: --out '.*d\.\.\.e*' ([0-9]* bytes): the files' paths would be [0-9]* bytes, more than 4095$" \
    "$out/last.err" && python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["status"]=="error" and s["exit_code"]==2 and s["files"]==[] and "--out" in s["error"], s' \
    "$out/last.out" && pass "a too long --out: exit 2, its start and end shown, nothing written" ||
    fail "a too long --out: $(cat "$out/last.err")"

# --- the files list names only files written; a later failure keeps the first one's message ---
expect 2 "--fix of no vertex and an unwritable --csv" "$bin" run --mesh "$meshes/ball.obj" \
    --fix 'z>1000' --steps 1 --out "$out/later" --csv /proc/nope/x.csv --json
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["files"] == [] and s["error"] == "--fix '"'z>1000'"' selects no vertex" and s["status_text"] == "invalid argument" and "/proc/nope/x.csv" in s["also_failed"], s' \
    "$out/last.out" && grep -q "^fiberfluid run: also: /proc/nope/x.csv: .*cannot write the file" "$out/last.err" &&
    pass "an unwritable --csv after a usage error: not listed, the first error kept, the second on stderr" ||
    fail "--csv after an error: $(cat "$out/last.out" "$out/last.err")"
mkdir -p "$out/later2/liver2.pvd" "$out/later2/csv-dir"     # a folder where the .pvd and the CSV go
expect 1 "a divergence, then the .pvd and the --csv cannot be written" "$bin" run \
    --mesh "$meshes/liver2.obj" --fix 'z>15.6' --gravity 0,0,-10 --steps 1 --young 1 \
    --surface-tension 0 --every 1 --no-obj --out "$out/later2" --csv "$out/later2/csv-dir" --json
python3 - "$out/last.out" <<'EOF' && grep -q "^fiberfluid run: step 1 of 1: diverged" "$out/last.err" &&
import json, sys
s = json.load(open(sys.argv[1]))
assert s["exit_code"] == 1 and s["error"] == "step 1 of 1" and "diverge" in s["status_text"], s
assert "liver2.pvd" in s["also_failed"] and "csv-dir" in s["also_failed"], s["also_failed"]
names = [f.rsplit("/", 1)[1] for f in s["files"]]
assert names == ["liver2_000.vtp"], names                  # frame 0 only: no .pvd, no CSV
EOF
    grep -q "^fiberfluid run: hint: try more --increments" "$out/last.err" &&
    pass "a .pvd and a CSV failing after a divergence: the divergence reported, they are not listed" ||
    fail "the .pvd after a divergence: $(cat "$out/last.out" "$out/last.err")"
mkdir -p "$out/later3/ball.pvd"
expect 1 "a .pvd that cannot be written (no earlier failure)" "$bin" run --mesh "$meshes/ball.obj" \
    --fix bottom --steps 1 --no-svg --out "$out/later3" --json
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["error"].endswith("ball.pvd") and "Is a directory" in s["message"] and not any(f.endswith(".pvd") for f in s["files"]) and len(s["files"]) == 2, s' \
    "$out/last.out" && pass "a .pvd not written: the error names it and why, not listed" ||
    fail "a .pvd not written: $(cat "$out/last.out")"

# --- "did you mean" only for a near word: nothing for a bare "--" or for short far words ---
for arg in -- --=3 --ab --x; do
    expect 2 "run $arg" "$bin" run --mesh "$meshes/ball.obj" "$arg"
    grep -q "unknown option '$arg' (the options" "$out/last.err" && ! grep -q "did you mean" "$out/last.err" &&
        pass "run $arg: no suggestion" || fail "run $arg: $(cat "$out/last.err")"
done
expect 2 "check --" "$bin" check -- "$meshes/ball.obj"
! grep -q "did you mean" "$out/last.err" && pass "check --: no suggestion" || fail "check --: $(cat "$out/last.err")"
expect 2 "run --bd (one edit from --bc)" "$bin" run --mesh "$meshes/ball.obj" --bd 1
grep -q "did you mean --bc?" "$out/last.err" && pass "--bd: did you mean --bc?" || fail "--bd: $(cat "$out/last.err")"

# --- the repair hint's commands, shell-quoted, run as pasted ---
mkdir -p "$out/hint" && cp "$meshes/liver.obj" "$out/hint/my liver's \$x.obj"
hinted="$(cd "$out/hint" && pwd)/my liver's \$x.obj"
expect 1 "run on \"my liver's \$x.obj\" (refused)" "$bin" run --mesh "$hinted" --fix top \
    --out "$out/hint/out"
sed -n 's/^fiberfluid run: hint: .*`fiberfluid \(check [^`]*\)`.*`fiberfluid \(repair [^`]*\)`.*/\1\n\2/p' \
    "$out/last.err" >"$out/hint/commands"
check_cmd=$(sed -n 1p "$out/hint/commands") repair_cmd=$(sed -n 2p "$out/hint/commands")
bin_path=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
if [ "$(wc -l <"$out/hint/commands")" = 2 ] &&
    (cd "$out/hint" && sh -c "\"\$0\" $check_cmd" "$bin_path" >check.out;
        [ $? = 1 ] && grep -q "42 unused vertices" check.out) &&
    (cd "$out/hint" && sh -c "\"\$0\" $repair_cmd" "$bin_path" >repair.out &&
        [ -s "my liver's \$x-repaired.obj" ]); then
    pass "the hint's check and repair commands run as pasted (quoted paths)"
else fail "the hint's commands: $(cat "$out/last.err") $(cat "$out/hint/commands")"; fi

# --- every VTK file the runs wrote, read by meshio (pip) as a user would ---
expect 0 "ball pressed by a box and probed by a sphere, all three formats" "$bin" run \
    --mesh "$meshes/ball.obj" --fix bottom --tool 'box:center=0,0,1.6,half=2,2,0.5,move=0,0,-0.2' \
    --tool 'sphere:center=1.35,0,0,radius=0.3,move=-0.1,0,0' --steps 2 --every 1 \
    --format vtp,vtu,vtk --no-svg --no-obj --out "$out/shapes"
venv=$build/venv
if { [ -x "$venv/bin/python" ] || python3 -m venv "$venv" >/dev/null 2>&1; } &&
    { "$venv/bin/python" -c 'import meshio' 2>/dev/null ||
        "$venv/bin/python" -m pip install -q --disable-pip-version-check meshio >"$out/pip.log" 2>&1; }
then
    expect 0 "meshio reads every .vtu and .vtk written, each .vtp equals its .vtu, the .pvd files" \
        "$venv/bin/python" "$(dirname "$0")/read_vtk.py" "$out/liver2" "$out/plates" "$out/grab" \
        "$out/shapes" "$out/help/probe" "$out/help/squeeze" "$out/xml/run" "$out/xml/named" \
        "$long" "$out/long240"
    cat "$out/last.out"
elif [ "${FBF_REQUIRE_MESHIO:-0}" = 1 ]; then
    fail "meshio could not be installed into $venv (FBF_REQUIRE_MESHIO=1): $(tail -3 "$out/pip.log" 2>/dev/null)"
else
    echo "test-cli: skipped: meshio could not be installed into $venv (no network?); CI sets FBF_REQUIRE_MESHIO=1"
fi

if [ "$failures" = 0 ]; then echo "test-cli: passed"; exit 0; fi
echo "test-cli: $failures FAILED"
exit 1
