"""Python callbacks: support functions, progress, young laws; exceptions never crash."""

from __future__ import annotations

import numpy as np
import pytest

import fiberfluid as ff

MESH = ff.Mesh.icosphere(2, 1.0)


def held_body(**kw) -> ff.Body:
    b = ff.Body(MESH, **kw)
    b.fix(np.abs(MESH.positions[:, 2]) < 0.05)
    return b


def box_support(d):
    return [2.0 if d[0] >= 0 else -2.0, 2.0 if d[1] >= 0 else -2.0, 1.0 if d[2] >= 0 else 0.0]


def test_support_callback_raising():
    calls = []

    def support(d):
        calls.append(1)
        if len(calls) > 50:
            raise RuntimeError("support broke")
        return box_support(d)

    with held_body() as b:
        t = b.add_tool("support", support=support, center=[0, 0, 0.5], position=[0, 0, 1.01])
        before, h = b.positions, b.state_hash
        t.set_pose([0, 0, 0.86])
        with pytest.raises(RuntimeError, match="support broke") as e:
            b.step(2)
        assert isinstance(e.value.__cause__, ff.Error)
        assert e.value.__cause__.status == ff.Status.NOT_FINITE
        assert np.array_equal(b.positions, before) and b.state_hash == h  # rolled back
        # The body goes on: a working support function steps.
        calls.clear()
        t.remove()
        t2 = b.add_tool("support", support=box_support, center=[0, 0, 0.5], position=[0, 0, 0.86])
        b.step(2)
        assert t2.contact.active_vertices > 0


def test_support_callback_wrong_shape():
    with held_body() as b:
        with pytest.raises(ValueError, match=r"shape \(2,\)"):
            b.add_tool("support", support=lambda d: [1.0, 2.0], position=[0, 0, 1.2])
            b.step(1)
        assert b.tools == []
        b.step(1)  # the tool was taken back


def test_support_callback_kept_alive():
    import gc

    with held_body() as b:
        b.add_tool("support", support=lambda d: box_support(d), center=[0, 0, 0.5], position=[0, 0, 0.95])
        gc.collect()  # the tool object and its ctypes callback live as long as the body
        b.step(1)
        assert b.tools[0].contact.active_vertices > 0


def test_progress_cancels():
    seen = []

    def progress(done, total):
        seen.append((done, total))
        return done >= 2

    with held_body(progress=progress) as b:
        b.set_acceleration([0, 0, -10])
        before, h = b.positions, b.state_hash
        with pytest.raises(ff.CancelledError) as e:
            b.step(5)
        assert e.value.status == ff.Status.CANCELLED
        assert seen == [(1, 5), (2, 5)]
        assert np.array_equal(b.positions, before) and b.state_hash == h
        seen.clear()
        # Accepted when it returns False; the clone calls the same callback.
        c = b.clone()
        c.set_acceleration([0, 0, -1])
        with pytest.raises(ff.CancelledError):
            c.step(3)
        c.close()


def test_progress_raising_cancels_and_reraises():
    def progress(done, total):
        raise KeyError("stop here")

    with held_body(progress=progress) as b:
        b.set_acceleration([0, 0, -10])
        h = b.state_hash
        with pytest.raises(KeyError) as e:
            b.step(3)
        assert isinstance(e.value.__cause__, ff.CancelledError)
        assert b.state_hash == h


def test_progress_counts():
    seen = []
    with held_body(progress=lambda d, t: seen.append(d)) as b:
        b.set_acceleration([0, 0, -10])
        b.step(4)
    assert seen == [1, 2, 3, 4]


def test_young_law_raising():
    def law(y0, strain):
        raise ZeroDivisionError("law")

    with held_body(mode="nonlinear", young_law=law) as b:
        b.set_acceleration([0, 0, -10])
        h = b.state_hash
        with pytest.raises(ZeroDivisionError):
            b.step(1)
        assert b.state_hash == h


def test_young_law_arguments():
    with pytest.raises(TypeError):
        ff.Body(MESH, young_law=3)
    with pytest.raises(TypeError):
        ff.Body(MESH, young_law=lambda y, s: y, young_law_user=2.0)
    with pytest.raises(TypeError):
        ff.Body(MESH, young_law_user=2.0)
    with pytest.raises(TypeError):
        ff.Body(MESH, progress=5)


def test_ctrl_c_in_a_step_with_progress_cancels():
    """SIGINT during a step is seen in the progress callback: the handler's exception (for
    Ctrl-C, KeyboardInterrupt) comes out of step(), the step rolled back. (pytest reserves
    KeyboardInterrupt, so the handler here raises another exception.)"""
    import os
    import signal

    class Interrupted(Exception):
        pass

    def handler(signum, frame):
        raise Interrupted()

    def progress(done, total):
        if done == 1:
            os.kill(os.getpid(), signal.SIGINT)
        return False

    old = signal.signal(signal.SIGINT, handler)
    try:
        with held_body(progress=progress) as b:
            b.set_acceleration([0, 0, -10])
            h = b.state_hash
            with pytest.raises(Interrupted) as e:
                b.step(4)
            assert isinstance(e.value.__cause__, ff.CancelledError)
            assert b.state_hash == h
    finally:
        signal.signal(signal.SIGINT, old)


def test_support_sphere_like_closed_form():
    """A ball as a Python support function pushes as the closed-form SPHERE (the C suite's
    tools/support_ball_presses_as_the_closed_form; 0.5.0 failed it with NOT_FINITE)."""
    import math

    def press(**tool):
        with held_body() as b:
            t = b.add_tool(position=[0, 0, 1.51], **tool)
            t.set_pose([0, 0, 1.46])
            b.step(2)
            return t.contact.force[2]

    closed = press(shape="sphere", radius=0.5)
    support = press(shape="support",
                    support=lambda d: 0.5 * d / math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2))
    assert support == pytest.approx(closed, rel=1e-6)


def test_callbacks_cannot_call_back_into_their_body():
    """A call on the body from its own progress callback or support function is refused (an
    Error naming why) and changes nothing: the step goes on as a body without it would."""
    refused = []
    holder = {}

    def try_everything(b):
        for call in (lambda: b.step(1), lambda: b.set_force(3, [0, 0, 1]),
                     lambda: b.fix(5, "xyz"), lambda: b.reset(), lambda: b.clone()):
            try:
                call()
            except ff.Error as e:
                refused.append("from inside one of the body's callbacks" in e.message)

    def progress(done, total):
        try_everything(holder["body"])
        return False

    with held_body(progress=progress) as a, held_body() as b:
        holder["body"] = a
        for x in (a, b):
            x.set_acceleration([0, 0, -10])
            x.step(3)
        assert len(refused) == 15 and all(refused)
        assert np.array_equal(a.positions, b.positions) and a.state_hash == b.state_hash

    refused.clear()

    def support(d):
        if "body" in holder and not refused:
            try_everything(holder["body"])
        return [0.5 * v / max(np.linalg.norm(d), 1e-300) for v in d]

    with held_body() as a:
        holder.pop("body")
        tool = a.add_tool("support", support=support, position=[0, 0, -1.45])
        holder["body"] = a
        a.set_acceleration([0, 0, -10])
        a.step(2)
        assert refused and all(refused)
        tool.close() if hasattr(tool, "close") else None
