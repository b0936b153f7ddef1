"""Results out of a Body (issue 23): the History and Body.ramp against the command line's press
bit for bit, selections, plane placements, fields, files, PyVista, plots, Jupyter, progress,
Ctrl-C, messages in Python terms, Tool as a context manager and a clean dir(fiberfluid)."""

import errno
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import fiberfluid as ff
from conftest import HERE, REPO, compile_c

FIX = "nearest:-0.39,-0.52,15.05:xy"
STEPS = 4  # the CI's squeeze has 14; 4 keeps each run near a second


def press(meshes: Path, steps: int = STEPS) -> ff.History:
    """The paddle press of .ci/run through Python."""
    mesh = ff.Mesh.load(meshes / "liver2.obj")
    body = ff.Body(mesh, young=30, surface_tension=3, density=1)
    body.fix(FIX)
    ff.Tool.plane_below(body)                      # --tool plane:z=min
    upper = ff.Tool.plane_above(body, 0.01)        # --tool plane:z=max+0.01
    return body.ramp(steps, gravity=(0, 0, -10), moves={upper: (0, 0, -0.7)})


def same_bits(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b and math.copysign(1, a) == math.copysign(1, b)


def test_history_equals_the_c_press_bit_for_bit(meshes, cc, libdir, tmp_path):
    """The same press written out in C against the library (python/tests/press_driver.c, the
    CLI's operations in its order) prints the same rows: every value == and of the same sign."""
    drv = compile_c(cc, HERE / "press_driver.c", tmp_path / "press_driver", libdir)
    r = subprocess.run([str(drv), str(meshes / "liver2.obj"), str(STEPS), "30", "3", "-10", FIX,
                        "-0.7"], capture_output=True, text=True,
                       env=dict(os.environ, LD_LIBRARY_PATH=str(libdir)))
    assert r.returncode == 0, r.stderr
    h = press(meshes)
    assert len(h) == STEPS + 1
    c_rows = [line.split() for line in r.stdout.splitlines()]
    assert len(c_rows) == len(h)
    for c_row, row in zip(c_rows, h.rows()):
        assert len(c_row) == len(row)
        for text, (name, value) in zip(c_row, row.items()):
            want = int(text) if isinstance(value, int) else float(text)
            assert same_bits(value, want), (row["step"], name, value, text)
    f = h.arrays()
    assert f["tool1_travel"][-1] == pytest.approx(0.7)   # the upper plate went down 0.7
    assert f["tool0_fz"][-1] < 0 < f["tool1_fz"][-1]      # pushed down and up
    assert f["load"].tolist() == [s / STEPS for s in range(STEPS + 1)]


def cli_binary() -> Path:
    for p in (REPO / "build" / "fiberfluid", Path(os.environ.get("FIBERFLUID_CLI", "/nonexistent"))):
        if p.is_file():
            return p
    pytest.skip(f"no fiberfluid command-line program in {REPO / 'build'} (make cli)")


def test_history_equals_the_cli_json_history(meshes, tmp_path):
    """The acceptance line of issue 23: `fiberfluid run ... --json`'s "history" == the
    History of the same press through Python, bit for bit ("%.17g" reads back exactly)."""
    exe = cli_binary()
    r = subprocess.run([str(exe), "run", "--mesh", str(meshes / "liver2.obj"), "--young", "30",
                        "--surface-tension", "3", "--gravity", "0,0,-10", "--fix", FIX,
                        "--tool", "plane:z=min", "--tool", "plane:z=max+0.01",
                        "--tool-move", "0,0,-0.7", "--steps", str(STEPS), "--json", "--out",
                        str(tmp_path / "out")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert_same_history(json.loads(r.stdout), press(meshes))


def assert_same_history(doc, h: ff.History) -> None:
    assert len(doc["history"]) == len(h)
    for cli_row, row in zip(doc["history"], h.rows()):
        assert list(cli_row) == list(row), "the columns and their order"
        for name, value in row.items():
            got = cli_row[name]
            if got is None:  # JSON null: not finite
                assert not math.isfinite(value), name
                continue
            want = int(got) if isinstance(value, int) else float(got)
            assert same_bits(value, want), (row["step"], name, value, got)


def test_ramp_of_forces_and_grabs_equals_the_cli(tmp_path):
    """--force SEL=F (summed where selections overlap) and --grab/--grab-move ramp as
    Body.ramp(forces=..., grabs=...) does, bit for bit."""
    exe = cli_binary()
    obj = tmp_path / "sphere.obj"
    ff.Mesh.icosphere(2, 1.0).save(obj)
    forces = {"z<-0.8": (0.01, 0.0, -0.05), "z<-0.9&x>0": (0.0, 0.02, 0.0)}
    args = [str(exe), "run", "--mesh", str(obj), "--young", "3", "--surface-tension", "3",
            "--gravity", "0,0,-3", "--fix", "top", "--grab", "0.9,0,0,0.35",
            "--grab-move", "0.1,0,0.05", "--steps", "3", "--increments", "2", "--json",
            "--no-vtk", "--no-obj", "--no-svg", "--out", str(tmp_path / "out")]
    for where, f in forces.items():
        args += ["--force", f"{where}={f[0]},{f[1]},{f[2]}"]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    body = ff.Body(ff.Mesh.load(obj), young=3, surface_tension=3, density=1)
    body.fix("top")
    grab = body.grab([0.9, 0, 0], 0.35)
    h = body.ramp(3, gravity=(0, 0, -3), forces=forces, grabs={grab: (0.1, 0, 0.05)}, increments=2)
    assert_same_history(json.loads(r.stdout), h)
    low = body.select("z<-0.9&x>0", rest=True)
    assert body.fields["applied_force"][low[0]] == pytest.approx([0.01, 0.02, -0.05], abs=1e-15)
    assert body.grab_force(grab)[0] > 0  # the grab pulls the patch out along +x


def test_select_refuses_a_nul_and_reads_inclusive_bounds():
    with hung_sphere() as b:
        with pytest.raises(ff.InvalidArgumentError, match="NUL"):
            b.select("z>0.5\0garbage")
        zmax = float(b.rest_positions[:, 2].max())
        assert b.select(f"z>={zmax!r}", rest=True).size >= 1   # inclusive: the top vertex
        assert b.select(f"z>{zmax!r}", rest=True).size == 0


def test_ramp_refuses_a_force_on_no_vertex():
    with hung_sphere() as b:
        with pytest.raises(ValueError, match="selects no vertex"):
            b.ramp(2, forces={"z>5": (0, 0, 1)})


# ---- recording a hand-written loop --------------------------------------------------------------

def hung_sphere(**kw) -> ff.Body:
    mesh = ff.Mesh.icosphere(2, 1.0)
    b = ff.Body(mesh, young=3.0, surface_tension=3.0, density=1.0, **kw)
    b.fix("z>0.8")
    return b


def test_record_rows_and_columns():
    with hung_sphere() as b:
        with ff.Tool.plane_below(b, gap=0.05) as plate:
            with b.record() as h:
                for k in range(1, 4):
                    b.set_acceleration([0, 0, -10 * k])
                    h.load = k / 3
                    b.step(2)
            b.step()  # not recorded
            f = h.arrays()
            assert plate.id == 0
        assert plate.removed and b.tools == []  # leaving the with removed it
        assert len(h) == 4 and f["step"].tolist() == [0, 1, 2, 3]
        assert math.isnan(f["load"][0]) and f["load"][1:].tolist() == [1 / 3, 2 / 3, 1.0]
        assert h.columns[:6] == ["step", "load", "pressure", "volume", "volume_ratio", "max_u"]
        assert h.columns[6:] == [f"tool0_{c}" for c in ("travel", "fx", "fy", "fz", "force", "area", "active")]
        assert f["max_u"][0] == 0 and np.all(np.diff(f["max_u"]) > 0)
        assert f["volume_ratio"] == pytest.approx(1, abs=1e-9)


def test_frame_is_pandas_or_numpy(monkeypatch):
    with hung_sphere() as b, b.record() as h:
        b.set_acceleration([0, 0, -5])
        b.step()
    pd = pytest.importorskip("pandas")
    df = h.frame()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == h.columns and len(df) == 2
    monkeypatch.setitem(sys.modules, "pandas", None)
    d = h.frame()
    assert isinstance(d, dict) and d["step"].dtype == np.int64 and d["pressure"].dtype == np.float64


def test_failed_step_adds_no_row():
    with hung_sphere() as b, b.record() as h:
        with pytest.raises(ff.InvalidArgumentError):
            b.step(0)
    assert len(h) == 1


def test_csv(tmp_path):
    with hung_sphere() as b, b.record() as h:
        b.set_acceleration([0, 0, -5])
        b.step()
    p = h.to_csv(tmp_path / "deep" / "h.csv")
    lines = p.read_text().splitlines()
    assert lines[0] == "step,load,pressure,volume,volume_ratio,max_u"
    assert lines[1].startswith("0,,")  # NaN load: empty
    assert float(lines[2].split(",")[2]) == h.arrays()["pressure"][1]


# ---- selections and placements -----------------------------------------------------------------

def test_select_words():
    with hung_sphere() as b:
        z = b.positions[:, 2]
        assert b.select("z>0.8").tolist() == np.flatnonzero(z > 0.8).tolist()
        top = b.select("top=0.1")
        assert top.tolist() == np.flatnonzero(z >= z.max() - 0.1 * (z.max() - z.min())).tolist()
        assert b.select("index:0,3-5").tolist() == [0, 3, 4, 5]
        near = b.select("nearest:0,0,-2")
        assert near.tolist() == [int(np.argmin(((b.positions - [0, 0, -2]) ** 2).sum(1)))]
        assert b.select("x>0&z<0").tolist() == np.flatnonzero((b.positions[:, 0] > 0) & (z < 0)).tolist()
        assert b.select("z>5").size == 0
        xs = b.positions[:, 0]
        assert b.select("top", up="x").tolist() == np.flatnonzero(xs >= xs.max() - 0.05 * np.ptp(xs)).tolist()
        with pytest.raises(ff.InvalidArgumentError, match="bad selection term 'w>3'"):
            b.select("w>3")
        with pytest.raises(ff.InvalidArgumentError, match="out of range"):
            b.select("index:1000")
        b.fix("nearest:0,0,-1:z")
        v = int(near[0])
        assert b.is_fixed(v) == ff.Axis.Z and b.is_fixed(int(b.select("z>0.8")[0])) == ff.Axis.ALL
        b.fix("nearest:0,0,-1:z", axes="xy")
        assert b.is_fixed(v) == ff.Axis.X | ff.Axis.Y


def test_plane_placements_are_the_cli_poses():
    with hung_sphere() as b:
        z = b.positions[:, 2]
        lo, hi = ff.Tool.plane_below(b), ff.Tool.plane_above(b, 0.01)
        assert lo.position.tolist() == [0, 0, z.min()]
        assert hi.position.tolist() == [0, 0, z.max() + 0.01]
        # cli/tools.c rotation_to: +z -> (-0, 0, 0, 1), -z -> (1, 0, 0, 0), bit for bit
        assert [math.copysign(1, v) for v in lo.rotation] == [-1, 1, 1, 1]
        assert lo.rotation.tolist() == [0, 0, 0, 1] and hi.rotation.tolist() == [1, 0, 0, 0]
        side = ff.Tool.plane_below(b, gap=0.2, axis="x")
        assert side.position.tolist() == [b.positions[:, 0].min() - 0.2, 0, 0]
        q = np.array(ff.plane_rotation([1, 1, 0]))
        assert np.linalg.norm(q) == pytest.approx(1)
        # q rotates +z onto the normal
        x, y, zq, w = q
        rz = [2 * (x * zq + w * y), 2 * (y * zq - w * x), 1 - 2 * (x * x + y * y)]
        assert rz == pytest.approx([2 ** -0.5, 2 ** -0.5, 0], abs=1e-15)


# ---- fields, files, PyVista, plots, Jupyter ------------------------------------------------------

@pytest.fixture()
def loaded():
    b = hung_sphere()
    ff.Tool.plane_below(b, gap=-0.05)  # 0.05 inside the sphere's bottom: contact
    b.set_forces([1, 2], [0, 0.5, 0])
    b.set_acceleration([0, 0, -10])
    b.step(3)
    yield b
    b.close()


def test_fields(loaded):
    f = loaded.fields
    u = loaded.displacements
    assert np.array_equal(f["displacement"], u)
    assert np.array_equal(f["displacement_magnitude"], np.linalg.norm(u, axis=1)) or \
        np.allclose(f["displacement_magnitude"], np.linalg.norm(u, axis=1), rtol=1e-15)
    assert np.array_equal(f["contact_force"], loaded.contact_forces) and np.any(f["contact_force"] != 0)
    assert np.array_equal(f["reaction"], loaded.reactions)
    assert f["applied_force"][1].tolist() == [0, 0.5, 0] and not f["applied_force"][3].any()
    assert f["fixed"].tolist() == loaded.fixed.tolist()


def test_save_vtp_vtu_vtk_ply_obj(loaded, tmp_path):
    out = tmp_path / "a" / "b"
    paths = {e: loaded.save(out / f"x.{e}") for e in ("vtp", "vtu", "vtk", "ply", "obj")}
    assert all(p.is_file() for p in paths.values())
    root = ET.parse(paths["vtp"]).getroot()  # well-formed XML; the values read back exactly
    arrays = {a.get("Name"): a.text.split() for a in root.iter("DataArray")}
    assert [float(v) for v in arrays["P"]] == [loaded.pressure]
    assert np.array_equal(np.array(arrays["displacement"], float).reshape(-1, 3), loaded.displacements)
    assert ff.Mesh.load(paths["obj"]).vertex_count == loaded.vertex_count
    meshio = pytest.importorskip("meshio")
    for e in ("vtu", "vtk"):
        m = meshio.read(paths[e])
        assert np.array_equal(m.points, loaded.positions)
        assert np.array_equal(m.point_data["reaction"], loaded.reactions)
        assert np.array_equal(m.cells_dict["triangle"], loaded.triangles)
    assert float(np.asarray(meshio.read(paths["vtu"]).field_data["V/V0"]).ravel()[0]) == \
        loaded.volume / loaded.rest_volume
    assert meshio.read(paths["ply"]).points.shape == (loaded.vertex_count, 3)


def test_save_errors(loaded, tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(ff.FileError, match=r"cannot write .*file/x\.vtp: Not a directory"):
        loaded.save(tmp_path / "file" / "x.vtp")
    with pytest.raises(ValueError, match="extension"):
        loaded.save(tmp_path / "x.stl")


def test_to_pyvista(loaded, monkeypatch):
    pv = pytest.importorskip("pyvista")
    m = loaded.to_pyvista()
    assert isinstance(m, pv.PolyData) and m.n_points == loaded.vertex_count
    assert m.n_cells == loaded.triangle_count
    assert np.array_equal(m.point_data["contact_force"], loaded.contact_forces)
    assert m.field_data["P"][0] == loaded.pressure and m.field_data["V/V0"][0] == loaded.volume / loaded.rest_volume
    r = pv.read(loaded.save(Path(os.environ.get("TMPDIR", "/tmp")) / f"ff_{os.getpid()}.vtp"))
    assert np.array_equal(r.point_data["displacement"], loaded.displacements)
    monkeypatch.setitem(sys.modules, "pyvista", None)
    with pytest.raises(ImportError, match="pip install pyvista"):
        loaded.to_pyvista()


def test_plot_matplotlib(loaded, monkeypatch):
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    monkeypatch.setitem(sys.modules, "pyvista", None)  # the fallback
    fig = loaded.plot(show=False)
    assert fig.axes and hasattr(fig, "savefig")


def test_repr_html(loaded):
    html = loaded._repr_html_()
    assert "<table>" in html and ">vertices<" in html and f">{loaded.vertex_count}<" in html
    assert "plane" in html and "max |u|" in html
    assert "<table>" in loaded.tools[0]._repr_html_() and ">vertices<" in ff.Mesh.icosphere(1, 1)._repr_html_()
    with hung_sphere() as b, b.record() as h:
        pass
    assert "<t" in h._repr_html_()


# ---- progress and Ctrl-C -------------------------------------------------------------------------

def test_progress_line_without_tqdm(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    with hung_sphere() as b:
        b.set_acceleration([0, 0, -10])
        b.step(3, progress=True)
    err = capsys.readouterr().err
    assert "increment 3/3" in err and err.endswith("\n")


def test_ctrl_c_cancels_the_step_and_rolls_back():
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals go to the main thread")
    mesh = ff.Mesh.icosphere(3, 1.0)
    with ff.Body(mesh, young=3.0, surface_tension=3.0) as b:
        b.fix(mesh.positions[:, 2] >= 0.8)
        b.set_acceleration([0, 0, -5])
        b.step(2)
        before = b.state_hash
        b.set_acceleration([0, 0, -10])
        timer = threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        try:
            with pytest.raises(KeyboardInterrupt) as info:
                b.step(100000)  # ~1 min uninterrupted
        finally:
            timer.cancel()
        assert isinstance(info.value.__cause__, ff.CancelledError)
        assert b.state_hash == before  # rolled back
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
        b.step(1)  # still usable
        assert b.state_hash != before


# ---- messages, context managers, the namespace ---------------------------------------------------

@pytest.mark.parametrize("c, py", [
    ("use FBF_MODE_NONLINEAR (linear mode", 'use mode="nonlinear" (linear mode'),
    ("take more increments (fbf_body_def.max_increments)", "take more increments (Body(max_increments=...))"),
    ("def.young_law returned a modulus <= 0", "young_law returned a modulus <= 0"),
    ("a sphere needs fbf_tool_def.radius > 0", "a sphere needs add_tool(radius=...) > 0"),
    ("unknown axis bits 9 (FBF_AXIS_ALL is 7)", 'unknown axis bits 9 (axes="xyz" is 7)'),
    ("FBF_SOLVER_AUTO or FBF_SOLVER_DENSE_LU", 'solver="auto" or solver="dense_lu"'),
    ("the paper's linearised volume row: use FBF_VOLUME_EXACT", 'the paper\'s linearised volume row: use volume="exact"'),
    ("set a tolerance (fbf_body_def.tolerance)", "set a tolerance (Body(tolerance=...))"),
])
def test_python_terms(c, py):
    assert ff.python_terms(c) == py


def test_real_messages_in_python_terms():
    with pytest.raises(ff.UnsupportedError) as e:
        ff.Body(ff.Mesh.icosphere(1, 1.0), model="elastic", mode="nonlinear")
    assert 'mode="linear"' in str(e.value) and "FBF_" not in str(e.value)
    with pytest.raises(ff.UnsupportedError) as e:
        ff.Body(ff.Mesh.icosphere(1, 1.0), model="elastic", solver="block")
    assert 'solver="dense_lu"' in e.value.message and "FBF_" not in e.value.message


def test_dir_is_clean():
    public = {n for n in dir(ff) if not n.startswith("_")}
    assert public == set(ff.__all__) - {"__version__"}
    assert ff.sweep.run  # the sweep helper is a plain attribute
    for leak in ("Optional", "Union", "annotations", "Any", "List"):
        assert leak not in dir(ff)


def test_mesh_save_makes_folders_and_names_the_reason(tmp_path):
    """The README's first snippet ends with body.to_mesh().save("out/hung.obj")."""
    m = ff.Mesh.icosphere(1, 1.0)
    p = tmp_path / "out" / "deeper" / "hung.obj"
    m.save(p)
    assert ff.Mesh.load(p).vertex_count == m.vertex_count
    (tmp_path / "file").write_text("")
    with pytest.raises(ff.FileError, match=r"cannot write .*file/x\.obj: Not a directory"):
        m.save(tmp_path / "file" / "x.obj")
    os.mkdir(tmp_path / "dir.obj")
    with pytest.raises(ff.FileError, match=r"cannot write .*dir\.obj: Is a directory"):
        m.save(tmp_path / "dir.obj")


def test_ramp_progress_and_moves_by_position(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    with hung_sphere() as b:
        plate = ff.Tool.plane_below(b, gap=0.1)
        h = b.ramp(3, gravity=[0, 0, -9], moves=[(0, 0, 0.3)], progress=True)
        assert "ramp: step 3/3" in capsys.readouterr().err
        assert h["tool0_travel"].tolist() == pytest.approx([0, 0.1, 0.2, 0.3], abs=1e-15)
        assert plate.position.tolist() == pytest.approx([0, 0, b.rest_positions[:, 2].min() - 0.1 + 0.3])
        with pytest.raises(ValueError, match="3 moves for 1 tools"):
            b.ramp(2, moves=[(0, 0, 0)] * 3)


# ---- review items 5, 6, 8 and the write-failure reason -------------------------------------------

def steps_counter(stop_at, action):
    """A progress callback that calls action() at the first increment of step stop_at."""
    seen = {"step": 0}

    def progress(done, total):
        if done == 1:
            seen["step"] += 1
        return action() if seen["step"] == stop_at and done == 1 else False
    return progress


def test_ramp_ctrl_c_keeps_its_history_on_the_exception():
    """A real SIGINT during step 3 of 5: KeyboardInterrupt, step 3 rolled back, e.history the
    rows 0..2 (the History the docstring promises)."""
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals go to the main thread")

    def sigint():
        os.kill(os.getpid(), signal.SIGINT)  # the handler Body.step installed sets its flag
        return False
    with hung_sphere(progress=steps_counter(3, sigint)) as b:
        with pytest.raises(KeyboardInterrupt) as info:
            b.ramp(5, gravity=(0, 0, -10), increments=2)
        h = info.value.history
        assert isinstance(h, ff.History) and not h.recording
        assert h["step"].tolist() == [0, 1, 2] and h["load"].tolist() == [0, 0.2, 0.4]
        assert isinstance(info.value.__cause__, ff.CancelledError)
        # the body is at step 2's shape: the cancelled step 3 rolled back
        assert h["max_u"][-1] == ff._results.max_displacement(b.displacements) > 0
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_ramp_failed_step_keeps_its_history_on_the_exception():
    with hung_sphere(progress=steps_counter(4, lambda: True)) as b:  # cancels step 4
        with pytest.raises(ff.CancelledError) as info:
            b.ramp(6, gravity=(0, 0, -10))
        assert info.value.history["step"].tolist() == [0, 1, 2, 3]
    with hung_sphere() as b:  # a grab that does not exist: refused at step 1, row 0 kept
        with pytest.raises(ff.InvalidArgumentError) as info:
            b.ramp(3, grabs={7: (0, 0, 1)})
        assert len(info.value.history) == 1
        assert "move_grab: grab 7 does not exist (ids come from Body.grab" in str(info.value)
        assert "fbf_" not in str(info.value)


def test_fix_selection_of_no_vertex_is_refused():
    with hung_sphere() as b:
        before = b.fixed.copy()
        with pytest.raises(ff.InvalidArgumentError, match=r"selection 'z>1000' takes no vertex"):
            b.fix("z>1000")
        with pytest.raises(ff.InvalidArgumentError, match=r"selection 'x>5:xy' takes no vertex"):
            b.fix("x>5:xy", axes="z")
        assert np.array_equal(b.fixed, before)  # nothing changed
        b.fix(np.array([], dtype=int))  # an empty index array is still not an error


def test_fix_selection_reads_up_and_rest():
    mesh = ff.Mesh.icosphere(2, 1.0)
    y_up = ff.Mesh(mesh.positions * [1.0, 2.0, 0.5], mesh.triangles)  # tall along y
    with ff.Body(y_up) as b:
        top_y = b.select("top", up="y")
        assert not np.array_equal(top_y, b.select("top"))
        b.fix("top", up="y")
        assert np.flatnonzero(b.fixed).tolist() == top_y.tolist()
    with hung_sphere() as b:
        b.set_acceleration([0, 0, -30])
        b.step(2)
        spec = "z<-0.95"
        rest, now = b.select(spec, rest=True), b.select(spec)
        assert rest.size and not np.array_equal(rest, now)  # the bottom sagged
        b.fix(spec, axes="z", rest=True)
        assert np.flatnonzero(b.fixed == ff.Axis.Z).tolist() == rest.tolist()


@pytest.mark.parametrize("c, py", [
    ("fix at least one per axis (fbf_body_fix) to stop", "fix at least one per axis (Body.fix) to stop"),
    ("fbf_body_set_tool_pose called from inside", "Tool.set_pose called from inside"),
    ("volume 9 is not an fbf_volume", "volume 9 is not a fiberfluid.Volume"),
    ("start from fbf_default_tool_def()", "start from Body.add_tool()"),
    ("fbf_body_get_positions_f: x", "Body.positions_f: x"),  # not in the table: the prefix rule
    ("vertex stride 14: must be at least 12", "the positions' row stride (14 bytes) must be at least 12"),
    ("need vertex_count >= 4 and triangle_count >= 4", "need at least 4 vertices and at least 4 triangles"),
])
def test_python_terms_of_c_names(c, py):
    assert ff.python_terms(c) == py


def c_message_literals():
    """The string literals of src/*.c (comments removed) that name an fbf_ identifier."""
    src = REPO / "src"
    if not (src / "body_step.c").is_file():
        pytest.skip(f"no C sources in {src} (set FIBERFLUID_REPO)")
    out = []
    for path in sorted(src.glob("*.c")):
        text = re.sub(r"/\*.*?\*/", " ", path.read_text(), flags=re.S)
        out += [s for s in re.findall(r'"((?:[^"\\\n]|\\.)*)"', text) if "fbf_" in s]
    return out


def test_every_c_name_in_a_message_has_its_python_name():
    """Every fbf_ name in a message string of the library is in the table, names something
    the package has (Body.fix, Tool.set_pose, fiberfluid.Mode...) and is gone once translated."""
    literals = c_message_literals()
    names = {n for s in literals for n in re.findall(r"\bfbf_[a-z0-9_]*[a-z0-9]", s)}
    assert {"fbf_body_fix", "fbf_body_step", "fbf_body_haptic_begin"} <= names and len(names) > 30
    for name in sorted(names):
        py = ff._results._FUNCTIONS.get(name)
        assert py is not None, f"{name} (in a message of src/*.c) has no Python name"
        obj = ff
        for part in py.rstrip("()").replace("fiberfluid.", "").split("."):
            obj = getattr(obj, part)  # AttributeError: a Python name that does not exist
    for s in literals:
        assert "fbf_" not in ff.python_terms(s), s


def test_real_messages_name_python_methods():
    with ff.Body(ff.Mesh.icosphere(1, 1.0)) as b:  # nothing fixed: singular
        b.set_acceleration([0, 0, -1])
        with pytest.raises(ff.SingularError) as e:
            b.step()
        assert "Body.fix" in str(e.value) and "fbf_" not in str(e.value)

    def reenter(done, total):
        b.set_acceleration([0, 0, -2])  # refused: the body is inside its step
    with hung_sphere(progress=reenter) as b:
        b.set_acceleration([0, 0, -1])
        with pytest.raises(ff.InvalidArgumentError) as e:
            b.step()
        assert str(e.value).startswith("Body.set_acceleration called from inside")
        assert "fbf_" not in str(e.value)
    with hung_sphere() as b:
        with pytest.raises(ff.InvalidArgumentError) as e:
            b.release_grab(3)
        assert "release_grab: grab 3 does not exist (ids come from Body.grab and end at " \
            "Body.release_grab)" in str(e.value)
        with pytest.raises(ff.InvalidArgumentError) as e:
            b.grab_force(3)
        assert str(e.value).startswith("grab_force: grab 3 does not exist")
        tool = b.add_tool("sphere", radius=0.2, position=(0, 0, -1.5), friction="stick")
        with pytest.raises(ff.Error) as e:
            b.haptic(tool)
        assert str(e.value).startswith("Body.haptic: ") and "fbf_" not in str(e.value)


def test_why_not_writable_creates_nothing(tmp_path):
    from fiberfluid._mesh import _why_not_writable
    target = tmp_path / "new.obj"
    assert _why_not_writable(target) == "the write failed (disk full?)"
    assert not target.exists()  # no empty file left behind
    (tmp_path / "file").write_text("x")
    assert _why_not_writable(tmp_path / "file" / "x.obj") == os.strerror(errno.ENOTDIR)
    assert _why_not_writable(tmp_path / "missing" / "x.obj") == os.strerror(errno.ENOENT)
    assert _why_not_writable(tmp_path) == os.strerror(errno.EISDIR)
    assert (tmp_path / "file").read_text() == "x"
