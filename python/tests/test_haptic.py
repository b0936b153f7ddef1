"""Body.haptic: the device's tick and the frame's sync through the package, against the C body's
own force after a step at the same pose (fbf_body_get_tool_force), on the plate where the
tick is the step's contact problem to rounding; the tool's force and pose read-outs; lifetime."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import fiberfluid as ff


def pressed_sphere(volume="paper"):
    mesh = ff.Mesh.icosphere(3, 1.0)
    body = ff.Body(mesh, young=3.0, surface_tension=3.0, density=0.0, volume=volume)
    body.fix(mesh.positions[:, 2] >= 0.8 - 1e-9)
    plate = body.add_tool("plane", position=[0, 0, -1.2])
    plate.set_pose([0, 0, -0.8])
    body.step(1)
    return body, plate


def test_tick_equals_the_full_step_on_a_plate():
    a, plate_a = pressed_sphere()
    b, plate_b = pressed_sphere()
    with a.haptic(plate_a) as h:
        for z in (-0.8, -0.79, -0.81):
            f, t = h.force([0.1, 0.0, z])
            assert h.info.exact and h.info.active > 5
            plate_b.set_pose([0.1, 0.0, z])
            b.step(1)
            fs, ts = plate_b.force
            assert fs[2] < 0
            assert np.linalg.norm(f - fs) <= 1e-9 * np.linalg.norm(fs)
            assert np.linalg.norm(t - ts) <= 1e-9 * np.linalg.norm(fs)
        h.sync()  # to the last pose given
        assert np.allclose(plate_a.pose[0], [0.1, 0.0, -0.81])
        assert np.linalg.norm(plate_a.force[0] - fs) <= 1e-9 * np.linalg.norm(fs)
        assert h.info.model == 1  # the info is of the last tick, taken before the sync
        h.force([0.1, 0.0, -0.81])
        assert h.info.model == 2
    assert h.closed
    with pytest.raises(ValueError):
        h.force([0, 0, -0.8])


def test_tool_force_is_the_contact_forces():
    body, plate = pressed_sphere()
    f, t = plate.force
    assert np.allclose(f, -body.contact_forces.sum(axis=0), rtol=1e-13, atol=1e-15)
    assert np.allclose(f, plate.contact.force, rtol=0, atol=0)
    pos, rot = plate.pose
    assert np.allclose(pos, [0, 0, -0.8]) and np.allclose(rot, [0, 0, 0, 1])


def test_bad_pose_and_lifetime():
    body, plate = pressed_sphere()
    h = body.haptic(plate)
    with pytest.raises(ff.NotFiniteError):
        h.force([0, float("nan"), -0.8])
    with pytest.raises(ff.InvalidArgumentError):
        h.force([0, 0, -0.8], [0, 0, 0, 2])
    body.close()  # ends the haptic first
    assert h.closed


def test_device_thread():
    body, plate = pressed_sphere("exact")
    h = body.haptic(plate)
    stop = threading.Event()
    forces = []

    def device():
        while not stop.is_set():
            forces.append(h.force([0.0, 0.0, -0.8])[0][2])

    t = threading.Thread(target=device)
    t.start()
    for _ in range(5):
        h.sync()
    stop.set()
    t.join()
    assert forces and all(f < 0 for f in forces)
    h.close()
