#!/usr/bin/env python3
"""Writes the seed inputs of fuzz_api into tests/fuzz/corpus/api/ (the decoding: README.md).

Run from the top of the tree: python3 tests/fuzz/seeds.py. The OBJ seeds in corpus/obj/ are
plain files, kept as they are."""
import math
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "api")


def P(x):
    """positive(): the byte for m * 10^e, m in 1..16, e in -7..7."""
    e = math.floor(math.log10(x) + 1e-9)
    m = round(x / 10 ** e)
    while m > 16:
        e, m = e + 1, round(x / 10 ** (e + 1))
    assert 1 <= m <= 16 and -7 <= e <= 7, x
    return [((e + 7) << 4) | (m - 1)]


def I(k):
    """value(): a small integer -16..15."""
    assert -16 <= k <= 15
    return [0x80 | (k + 16)]


ZERO = [0x60]


def S(i):
    """value(): special(i): 0 NaN, 1 inf, 2 -inf, 3 1e300, 4 -1e300, 5 DBL_MAX, ..., 9 -0."""
    return [0xA0 | i]


def RAW(x):
    """value(): an IEEE double."""
    return [0xC0] + list(struct.pack("<d", x))


def mesh(kind, *rest):
    return [kind] + [b for part in rest for b in part]


def octahedron(r=1.0):
    return mesh(0, P(r), [0])


def icosphere(sub, r=1.0):
    return mesh(1, P(r), [sub], [0])


def torus(r=2.0, minor_tenths=4, segments=6, rings=4):
    return mesh(2, P(r), [minor_tenths - 1], [segments - 3], [rings - 3], [0])


def dome(segments=8, rings=3, r=1.0, height_tenths=7):
    return mesh(3, P(r), [segments - 3], [rings - 2], [height_tenths - 1], [0])


SOLVER = {"auto": 0, "dense_lu": 1, "block": 2, "sparse": 3, "sparse_lu": 4}  # in a full build


def define(young=3.0, gamma=3.0, density=1, mode=0, solver="auto", bc=0, cutoff=None,
           cull=0, recull=0, stiffness=None, alpha=None, fail_create=None, max_increments=None,
           volume=None, stepping=0, tolerance=0, max_move=None):
    """volume (0 exact, 1 paper, or a raw byte >= 0xF0) switches on the 0.3.0 fields (bit 1 of
    the mode byte): stepping (0 midpoint, 1 Euler, or a raw byte), tolerance (a number for
    positive(), or a list for value()), max_move (None: the default 1, "inf", a number for
    positive(), a list for value())."""
    flags = 1 | (cull << 1) | (recull << 2) | ((stiffness is not None) << 3) \
        | ((alpha is not None) << 4) | ((fail_create is not None) << 5) \
        | ((max_increments is not None) << 7)
    out = [flags] + P(young)
    out += [0] if gamma == 0 else [1] + P(gamma)
    out += [1] if density == 1 else [0] if density == 0 else [2] + P(density)
    out += [mode | (2 if volume is not None else 0), SOLVER[solver], bc]
    out += [0] if cutoff is None else [1, cutoff]
    if stiffness is not None:
        out += [0] + P(stiffness)
    if alpha is not None:
        out += [alpha & 0xFF]
    if fail_create is not None:
        out += [fail_create - 1]
    if max_increments is not None:
        assert 1 <= max_increments <= 8
        out += [max_increments - 1]
    if volume is not None:
        out += [volume, stepping]
        out += [0] if tolerance == 0 else [3] + tolerance if isinstance(tolerance, list) \
            else [1] + P(tolerance)
        out += [0] if max_move is None else [2] if max_move == "inf" \
            else [3] + max_move if isinstance(max_move, list) else [1] + P(max_move)
    return out


def fix(v, axes=7): return [0, v, axes]
def accel(x, y, z): return [1] + x + y + z
def force(v, x, y, z): return [2, v] + x + y + z
def displace(sel, v, x, y, z): return [3, sel, v] + x + y + z
def step(n): return [4, n - 1]
def step_raw(b): return [4, b]
def reset(): return [6]
def reads(): return [7]
def support(sel=0): return [8, sel]
def null_call(which, v=0): return [9, which, v]
def fail_alloc(after): return [10, after - 1]
def cancel(after): return [10, 0x80 | (after - 1)]
def gravity(g): return [11] + P(g)
def set_volume(b, *rest): return [12, b] + [x for part in rest for x in part]


# Tools (the ops 13-16, README.md): lengths relative to the mesh size, poses around its centre.
def L(x):
    """tool_length(): the byte for x mesh sizes, x in 1/16 .. 2 (steps of 1/16)."""
    k = round(16 * x - 1)
    assert 0 <= k < 32, x
    return [k]


L_ZERO, L_MINUS, L_NAN, L_INF = [0xC0], [0xC1], [0xC2], [0xC3]
ROT_IDENTITY, ROT_FLIP_X = [0x00], [0x40]  # the identity; half a turn about x (a plane faces down)


def ROT(x, y, z, w):
    """A rotation from four int8 (normalised by the harness)."""
    return [0x80] + [v & 0xFF for v in (x, y, z, w)]


def ROT_SPECIAL(k):
    """0: identity * 1.01, 1: * (1 + 5e-7) (unit to 1e-6), 2: * (1 + 2e-6), 3: zero, 4: NaN w,
    5: inf x, 6: (0, 0, 0, -1), ... (README.md)."""
    return [0xE0 | k]


def pose(dx, dy, dz, rot=ROT_IDENTITY):
    """The position: the mesh's centre + (dx, dy, dz) mesh sizes, each in -1.5 .. 1.5."""
    out = []
    for o in (dx, dy, dz):
        b = round((o / 1.5 + 1) / 2 * 239)
        assert 0 <= b < 0xF0, o
        out.append(b)
    return out + rot


POS_NAN = [0xF0, 0xA0]  # an axis of the pose: value() NaN


FRICTION_NONE, FRICTION_STICK, FRICTION_BAD = 0, 1, 3
BAD_STRUCT_SIZE, NULL_DEF, NULL_ID = 2 << 2, 3 << 2, (3 << 2) | 16
PLANE, BOX, SPHERE, CAPSULE, CYLINDER, HULL, SUPPORT, BAD_SHAPE = range(8)


def add_tool(shape, sizes=(), where=None, flags=FRICTION_NONE):
    """sizes: the shape's bytes (L(...) lists; a HULL's: see hull())."""
    return [13, flags, shape] + [b for part in sizes for b in part] + (where or pose(0, 0, 0))


def hull(points, scale=1.0, mode=0):
    """A HULL's bytes: points in -1 .. 1 of the scale (mesh sizes); mode 2 all at z = 0, 3 the
    last z NaN."""
    n = len(points)
    assert 4 <= n <= 12
    h = (n - 4) + 9 * ((16 * mode + 8) // 9)  # h % 9 = n - 4, (h >> 4) & 3 = mode
    while h % 9 != n - 4 or (h >> 4) & 3 != mode:
        h += 1
    return [[h], L(scale), [round(c * 127) & 0xFF for p in points for c in p]]


def support_fn(box=0, nan=0, sizes=()):
    """SUPPORT: a sphere (sizes: its radius) or a box (3 half extents); nan 0 never, 1 along
    directions with z < -0.5, 2 always NaN."""
    return [[box | ((nan + 1 if nan else 0) << 1)]] + list(sizes)


def tool_pose(tool, where, nulls=0):
    """tool: the index into the live tools (< 0xF0), or a raw byte (0xF0.. bad ids)."""
    return [14, 0xF8 | nulls if nulls else tool] + where


def remove_tool(tool): return [15, tool]
def tool_reads(): return [16]


BAD_ID_MINUS_1, BAD_ID_INT_MIN, BAD_ID_INT_MAX, BAD_ID_NEXT, BAD_ID_64, BAD_ID_REMOVED = \
    range(0xF0, 0xF6)

OCTAHEDRON = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]


def near(ratio):
    """set_volume's byte for rest * ratio, ratio in 0.9375 .. 1.062 (steps of 1/1024)."""
    b = round((ratio - 1.0) * 1024) + 64
    assert 0 <= b < 0x80, ratio
    return b


def far(ratio):
    """set_volume's byte for rest * ratio, ratio in 0.25 .. 3.22 (steps of 1/32)."""
    b = round((ratio - 0.25) * 32) + 128
    assert 0x80 <= b < 0xE0, ratio
    return b


VOLUME_REST, VOLUME_NOW, VOLUME_ZERO, VOLUME_MINUS_REST, VOLUME_NAN, VOLUME_INF = range(0xE0, 0xE6)


SEEDS = {
    "octahedron_gravity": octahedron() + define() + support() + gravity(10) + step(2) + reads()
    + force(3, I(1), ZERO, I(-2)) + step(4) + reads() + reset() + reads() + step(1),
    "icosphere1_nonlinear_law": icosphere(1) + define(mode=1, solver="block", alpha=16)
    + support(1) + gravity(1) + step(8) + force(5, I(0), I(3), I(0)) + step(3) + reads(),
    "icosphere0_dense_lu": icosphere(0) + define(solver="dense_lu", stiffness=1e7)
    + fix(0) + accel(I(1), I(-1), I(-9)) + step(5) + reads() + reset() + step(1),
    "torus_cull_sparse": torus() + define(mode=1, solver="sparse", cull=1, recull=1)
    + support(3 | (7 << 2)) + gravity(5) + step(4) + reads(),
    "torus_cutoff": torus(segments=5, rings=3) + define(cutoff=8) + support() + gravity(2)
    + step(2) + reads(),
    "dome_eliminate_displacement": dome() + define(solver="sparse_lu", bc=1, gamma=0)
    + support() + fix(1, 7) + displace(1, 1, I(1), ZERO, I(-1)) + step(3) + reads()
    + displace(3, 1, ZERO, ZERO, I(1)) + step(2) + reads(),
    "octahedron_failing_create": octahedron() + define(fail_create=6) + support() + step(1),
    "octahedron_failing_step": octahedron() + define(mode=1) + support() + gravity(10)
    + fail_alloc(1) + step(2) + fail_alloc(3) + step(2) + step(2) + reads(),
    "octahedron_bad_calls": octahedron() + define() + step(1) + fix(0xF0, 7) + fix(2, 0xF9)
    + accel(S(0), ZERO, ZERO) + force(0xF1, I(1), I(1), I(1)) + force(1, S(1), ZERO, ZERO)
    + displace(0, 2, I(1), ZERO, ZERO) + null_call(0) + null_call(1, 2) + null_call(2, 2)
    + support() + step_raw(0xFC) + step_raw(0xFB) + reads() + step(1),
    "octahedron_huge_loads": octahedron() + define() + support() + accel(ZERO, ZERO, S(3))
    + step(1) + force(2, S(5), ZERO, ZERO) + step(1) + accel(RAW(1e154), ZERO, ZERO) + step(8)
    + reads(),
    "dome_small_world": dome(segments=4, rings=2, r=1e-5) + define(young=1e-3, density=1000)
    + support() + gravity(10) + step(8) + reads(),
    "icosphere1_free_fix": icosphere(1) + define() + support(1) + gravity(10) + step(2)
    + fix(0, 0) + fix(0, 5) + displace(3, 0, I(1), ZERO, ZERO) + step(2) + reset() + reads(),
    "icosphere1_cancel": icosphere(1) + define(mode=1) + support() + gravity(10) + cancel(3)
    + step(5) + step(2) + cancel(1) + step(1) + reads(),
    "octahedron_max_increments": octahedron() + define(max_increments=3) + support() + gravity(10)
    + step(4) + step(3) + reads(),
    "icosphere1_set_volume": icosphere(1) + define(volume=0) + support(1) + gravity(10)
    + set_volume(near(1.03125)) + step(4) + reads() + set_volume(VOLUME_ZERO)
    + set_volume(VOLUME_NAN) + set_volume(VOLUME_MINUS_REST) + set_volume(VOLUME_INF)
    + set_volume(0xF0, S(1)) + set_volume(far(0.75)) + step(3) + reads() + reset() + step(1)
    + reads(),
    "octahedron_adaptive_euler_set_volume": octahedron() + define(mode=1, volume=0, stepping=1,
    tolerance=1e-3, max_move="inf") + support() + gravity(10) + set_volume(far(1.25)) + step(2)
    + reads() + set_volume(VOLUME_NOW) + step(1) + set_volume(VOLUME_REST) + step(2) + reads(),
    "dome_paper_scheme_bad_fields": dome(segments=5, rings=2) + define(volume=1, stepping=1,
    tolerance=[0xA0], max_move=[0x60]) + support() + gravity(10) + step(2),
    # tools (ops 13-16): a plate under the octahedron and a paddle pressing its top from above,
    # moved down over the steps, read, then removed
    "octahedron_plate_paddle": octahedron() + define() + support()
    + add_tool(PLANE, where=pose(0, 0, -1.0)) + add_tool(PLANE, where=pose(0, 0, 0.95, ROT_FLIP_X))
    + step(2) + tool_reads() + tool_pose(1, pose(0, 0, 0.8, ROT_FLIP_X)) + step(3) + tool_reads()
    + reads() + remove_tool(1) + step(1) + tool_reads() + reset() + tool_reads() + step(1),
    # every shape, and the calls that must fail: zero, NaN and infinite sizes, a flat hull, a NaN
    # point, bad rotations and positions, friction, struct_size, NULL def and id, bad ids
    "icosphere0_tool_shapes_bad_calls": icosphere(0) + define() + support(1)
    + add_tool(BOX, [L_ZERO, L(0.5), L(0.5)]) + add_tool(SPHERE, [L_NAN])
    + add_tool(CAPSULE, [L(0.3), L_INF]) + add_tool(HULL, hull(OCTAHEDRON, 0.5, mode=2))
    + add_tool(HULL, hull(OCTAHEDRON, 0.5, mode=3)) + add_tool(BAD_SHAPE)
    + add_tool(SPHERE, [L(0.5)], pose(0, 0, 0, ROT_SPECIAL(0)))
    + add_tool(SPHERE, [L(0.5)], POS_NAN + pose(0, 0, 0)[1:])
    + add_tool(PLANE, flags=FRICTION_BAD) + add_tool(PLANE, flags=BAD_STRUCT_SIZE)
    + add_tool(PLANE, flags=NULL_DEF) + add_tool(PLANE, flags=NULL_ID)
    + add_tool(HULL, hull(OCTAHEDRON, 1.0), pose(1.3, 0, 0))
    + add_tool(CAPSULE, [L(0.25), L(0.5)], pose(-1.05, 0, 0), FRICTION_STICK)
    + tool_pose(BAD_ID_MINUS_1, pose(0, 0, 0)) + tool_pose(BAD_ID_NEXT, pose(0, 0, 0))
    + tool_pose(0, pose(1.2, 0, 0), nulls=1) + tool_pose(0, pose(1.2, 0, 0, ROT_SPECIAL(2)))
    + tool_pose(0, pose(1.2, 0, 0, ROT_SPECIAL(1))) + remove_tool(BAD_ID_INT_MAX)
    + step(2) + tool_reads() + add_tool(CYLINDER, [L(0.25), L(0.25)], pose(0, 1.1, 0))
    + add_tool(BOX, [L(0.75), L(0.5), L(0.25)], pose(0, -1.1, 0, ROT(0, 0, 1, 127)))
    + step(2) + tool_reads() + remove_tool(0) + remove_tool(BAD_ID_REMOVED) + step(1)
    + tool_reads() + reads(),
    # no vertex fixed: held by a sticking plate alone under gravity; a support function that
    # answers NaN must fail the step, cleanly; removing the plate makes the step SINGULAR again
    "icosphere1_held_by_tools_support_fn": icosphere(1) + define() + gravity(10) + step(1)
    + add_tool(PLANE, where=pose(0, 0, -0.98), flags=FRICTION_STICK) + step(2) + tool_reads()
    + add_tool(SUPPORT, support_fn(box=1, sizes=[L(0.25), L(0.25), L(0.25)]), pose(0, 0, 1.1))
    + step(1) + tool_reads()
    + add_tool(SUPPORT, support_fn(nan=2, sizes=[L(0.3)]), pose(1.1, 0, 0)) + step(1)
    + remove_tool(2) + add_tool(SUPPORT, support_fn(nan=1, sizes=[L(0.3)]), pose(-1.1, 0, 0))
    + step(1) + tool_reads() + remove_tool(0) + remove_tool(0) + remove_tool(0) + step(1),
}

if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    for name, data in SEEDS.items():
        with open(os.path.join(OUT, name + ".bin"), "wb") as f:
            f.write(bytes(data))
