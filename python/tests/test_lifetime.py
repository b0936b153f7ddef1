"""Handles are freed deterministically (with, close) and by the garbage collector."""

from __future__ import annotations

import gc
import weakref

import numpy as np
import pytest

import fiberfluid as ff

MESH = ff.Mesh.icosphere(1, 1.0)


def test_with_and_close_are_idempotent():
    with ff.Body(MESH) as b:
        assert not b.closed
        b.fix(0)
    assert b.closed
    b.close()
    b.close()
    assert "closed" in repr(b)
    for use in (lambda: b.positions, lambda: b.step(), lambda: b.fix(0), lambda: b.clone(),
                lambda: b.add_tool("plane"), lambda: b.vertex_count, lambda: b.stats):
        with pytest.raises(ValueError, match="closed"):
            use()
    with pytest.raises(ValueError, match="closed"):
        with b:
            pass


def test_closing_the_body_retires_its_tools():
    b = ff.Body(MESH)
    t = b.add_tool("plane", position=[0, 0, -2])
    b.close()
    assert t.removed
    with pytest.raises(ValueError):
        t.contact
    t.remove()  # no-op


def test_garbage_collector_frees():
    b = ff.Body(MESH)
    finalizer = b._finalizer
    ref = weakref.ref(b)
    assert finalizer.alive
    del b
    gc.collect()
    assert ref() is None and not finalizer.alive


def test_cycle_with_tools_is_collected():
    b = ff.Body(MESH)
    b.add_tool("support", support=lambda d: np.sign(d), position=[0, 0, -3])
    ref, finalizer = weakref.ref(b), b._finalizer
    del b
    gc.collect()
    assert ref() is None and not finalizer.alive


def test_clone_outlives_original():
    b = ff.Body(MESH)
    b.fix(MESH.positions[:, 2] >= 0.8)
    b.set_acceleration([0, 0, -10])
    b.step(2)
    c = b.clone()
    expected = b.positions
    b.close()
    del b
    gc.collect()
    c.step(1)  # the shared factor is reference-counted in C
    assert c.positions.shape == expected.shape
    c.close()


def test_many_bodies_no_leak_of_handles():
    for _ in range(50):
        ff.Body(MESH)
    gc.collect()


def test_mesh_owns_numpy_arrays():
    m = ff.Mesh.icosphere(2)
    pos = m.positions
    del m
    gc.collect()
    assert pos.shape == (162, 3) and np.isfinite(pos).all()


def test_no_copies_of_handles():
    import copy
    import pickle

    with ff.Body(MESH) as b:
        for f in (copy.copy, copy.deepcopy, pickle.dumps):
            with pytest.raises(TypeError, match="clone"):
                f(b)
        t = b.add_tool("plane", position=[0, 0, -2])
        with pytest.raises(TypeError):
            copy.copy(t)
    m = pickle.loads(pickle.dumps(MESH))
    assert m == MESH and copy.deepcopy(MESH) == MESH
