"""The ctypes mirror of the C structs has the C compiler's layout: every sizeof and offsetof."""

from __future__ import annotations

import ctypes
import subprocess

import pytest

import fiberfluid as ff
from fiberfluid import _lib
from conftest import compile_c


def test_struct_layout(cc, tmp_path):
    lines = ["#include <fiberfluid.h>", "#include <stddef.h>", "#include <stdio.h>", "int main(void) {"]
    for cname, struct in _lib.STRUCTS.items():
        lines.append(f'    printf("{cname} sizeof %zu\\n", sizeof({cname}));')
        for field, _ in struct._fields_:
            lines.append(f'    printf("{cname} {field} %zu\\n", offsetof({cname}, {field}));')
    lines += ["    return 0;", "}"]
    src = tmp_path / "layout.c"
    src.write_text("\n".join(lines) + "\n")
    exe = compile_c(cc, src, tmp_path / "layout")
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    seen = 0
    for line in out.splitlines():
        cname, field, value = line.split()
        struct = _lib.STRUCTS[cname]
        py = ctypes.sizeof(struct) if field == "sizeof" else getattr(struct, field).offset
        assert py == int(value), f"{cname}.{field}: ctypes {py}, C {value}"
        seen += 1
    assert seen == sum(len(s._fields_) + 1 for s in _lib.STRUCTS.values())


def test_header_version_matches(cc, tmp_path):
    """The package mirrors the header in include/ (FBF_VERSION_NUMBER, FBF_ERROR_SIZE, enums)."""
    src = tmp_path / "version.c"
    src.write_text(
        "#include <fiberfluid.h>\n#include <stdio.h>\nint main(void) {\n"
        '    printf("%d %d %d %d %d %d %u\\n", FBF_VERSION_NUMBER, FBF_ERROR_SIZE, (int)FBF_E_DIVERGED,\n'
        "           (int)FBF_SOLVER_SPARSE_LU, (int)FBF_TOOL_SUPPORT, (int)FBF_FRICTION_STICK, FBF_AXIS_ALL);\n"
        "    return 0;\n}\n"
    )
    exe = compile_c(cc, src, tmp_path / "version")
    vals = [int(v) for v in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()]
    assert vals == [_lib.HEADER_VERSION_NUMBER, ff.ERROR_SIZE, ff.Status.DIVERGED,
                    ff.Solver.SPARSE_LU, ff.ToolShape.SUPPORT, ff.Friction.STICK, ff.Axis.ALL]


def test_library_version():
    assert ff.__version__ == _lib.HEADER_VERSION_STRING
    major, minor, patch = (int(v) for v in ff.library_version().split("."))
    assert (major, minor) == (_lib.HEADER_MAJOR, _lib.HEADER_MINOR) and patch >= _lib.HEADER_PATCH
    lib = _lib.load()
    assert lib.version_number == lib.cdll.fbf_version()
    assert lib.version[:2] == (_lib.HEADER_MAJOR, _lib.HEADER_MINOR)


def test_defs_initialised_by_library():
    """fbf_body_def_init accepted the mirror's size and filled the documented defaults."""
    lib = _lib.load()
    d = _lib.new_body_def(lib)
    assert d.struct_size == ctypes.sizeof(_lib.BodyDef)
    assert d.header_version == _lib.HEADER_VERSION_NUMBER
    assert list(d.young) == [1.0, 1.0, 1.0]
    assert d.density == 1.0 and d.surface_tension == 0.0
    assert d.max_increments == 1000000 and d.fixed_stiffness == 1e9
    assert d.refactor_iterations == 30 and d.column_cache_bytes == 64 << 20
    assert d.bc == ff.BC.ELIMINATE and d.max_increment_displacement == 1.0
    t = _lib.new_tool_def(lib)
    assert list(t.rotation) == [0, 0, 0, 1] and t.shape == ff.ToolShape.PLANE


def test_larger_def_refused_by_library():
    """The size check works: a def larger than the library's is refused by fbf_body_def_init."""
    lib = _lib.load()
    buf = ctypes.create_string_buffer(ctypes.sizeof(_lib.BodyDef) + 64)
    st = lib.fbf_body_def_init(ctypes.cast(buf, ctypes.POINTER(_lib.BodyDef)), len(buf), 9999)
    assert st == ff.Status.INVALID_ARGUMENT


def _header_functions():
    """(every FBF_API function of include/fiberfluid.h, those of its "Old names" block)."""
    import re

    from conftest import INCLUDE

    header = (INCLUDE / "fiberfluid.h")
    if not header.is_file():
        pytest.skip("no header")
    raw = header.read_text()
    # The block's heading: a rule of '=' and "N. Old names (aliases, kept until 1.0)".
    heading = re.compile(r"/\* =+\n \* \d+\. Old names \(aliases, kept until 1\.0\)")
    found = heading.findall(raw)
    assert len(found) == 1, f"no single 'Old names' section in {header}"
    old = raw.partition(found[0])[2].partition("*/")[2]  # after the heading comment
    decl = re.compile(r"FBF_API\s+[^;{]*?\b(fbf_\w+)\s*\(")

    def functions(text):
        return set(decl.findall(re.sub(r"/\*.*?\*/", "", text, flags=re.S)))

    return functions(raw), functions(old)


def test_every_function_of_the_header_is_wrapped():
    """Each FBF_API function in include/fiberfluid.h has a prototype here (and the library has
    it), or is an old name listed in _lib.ALIASES: a function added to the header fails this
    test until the package wraps it."""
    declared, old_names = _header_functions()
    assert declared, "no FBF_API declaration found"
    assert declared - set(_lib.PROTOTYPES) - set(_lib.ALIASES) == set()
    assert _lib.load().missing == []


def test_old_names_are_aliases():
    """The header's "Old names" block is exactly _lib.ALIASES; each old name's new name is
    declared and wrapped (the package calls the new names only), and the library exports both."""
    declared, old_names = _header_functions()
    assert old_names == set(_lib.ALIASES)
    assert set(_lib.ALIASES.values()) <= declared & set(_lib.PROTOTYPES)
    assert not set(_lib.ALIASES) & set(_lib.PROTOTYPES)
    lib = _lib.load()
    for old, new in _lib.ALIASES.items():
        assert hasattr(lib.cdll, old) and hasattr(lib.cdll, new), (old, new)


def test_old_names_answer_as_the_new_ones():
    """On a loaded body, each old name returns what its new name does (same prototype)."""
    lib = _lib.load()
    mesh = ff.Mesh.icosphere(1, 1.0)
    body = ff.Body(mesh, young=3.0)
    body.fix(mesh.positions[:, 2] >= 0.8)
    body.set_acceleration([0.0, 0.0, -1.0])
    body.step(1)
    for old, new in _lib.ALIASES.items():
        restype, argtypes = _lib.PROTOTYPES[new]
        fn = getattr(lib.cdll, old)
        fn.restype, fn.argtypes = restype, argtypes
        extra = [3] if len(argtypes) == 2 else []
        for handle in (body._h, None):
            a, b = fn(handle, *extra), getattr(lib, new)(handle, *extra)
            assert a == b or (a != a and b != b), (old, a, b)  # NaN for NULL


def test_library_without_the_new_names(monkeypatch):
    """A library built before a rename has only the old name: it is bound under the new one."""
    proto = (ctypes.c_double, [ctypes.c_void_p])
    monkeypatch.setitem(_lib.PROTOTYPES, "fbf_body_get_not_exported", proto)
    monkeypatch.setitem(_lib.ALIASES, "fbf_body_pressure", "fbf_body_get_not_exported")
    lib = _lib.Library(_lib.load().path, "test")
    assert "fbf_body_get_not_exported" not in lib.missing
    assert lib.fbf_body_get_not_exported(None) != lib.fbf_body_get_not_exported(None)  # NaN
