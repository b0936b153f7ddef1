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
    # the clone is the same state, bit for bit
    assert np.array_equal(c.positions, expected)
    assert c.state_hash == b.state_hash
    assert np.array_equal(c.fixed, b.fixed)
    # what one more step under a new load gives for a clone made while the original lives
    new_load = [0, -1, -12]
    with b.clone() as fresh:
        fresh.set_acceleration(new_load)
        fresh.step(1)
        expected_step = fresh.positions
        expected_hash = fresh.state_hash
    assert not np.array_equal(expected_step, expected)  # the step moves the body
    b.close()
    del b
    gc.collect()
    assert np.array_equal(c.positions, expected)  # untouched by the original's destruction
    c.set_acceleration(new_load)
    c.step(1)  # the shared factor is reference-counted in C
    assert np.array_equal(c.positions, expected_step)
    assert c.state_hash == expected_hash
    c.close()


def test_many_bodies_no_leak_of_handles(monkeypatch):
    """Every handle the package gets from C (create, clone) is destroyed exactly once when its
    Body goes away: dropped (reference counting), collected in a cycle (a tool's support
    callback refers back to its body) or closed (and then not destroyed again)."""
    lib = ff._lib.load()
    destroy = lib.fbf_body_destroy
    destroyed = []

    def counting_destroy(handle):
        destroyed.append(handle)
        destroy(handle)

    # Body._adopt binds lib.fbf_body_destroy into the finalizer of each new handle
    monkeypatch.setattr(lib, "fbf_body_destroy", counting_destroy)
    created = []
    finalizers = []
    for i in range(60):
        b = ff.Body(MESH)
        created.append(b._handle)
        finalizers.append(b._finalizer)
        kind = i % 4
        if kind == 1:  # a clone: a second handle
            c = b.clone()
            created.append(c._handle)
            finalizers.append(c._finalizer)
            del c
        elif kind == 2:  # a reference cycle through a tool
            b.add_tool("support", support=lambda d, b=b: np.sign(d), position=[0, 0, -3])
        elif kind == 3:  # closed explicitly, then dropped
            b.close()
            b.close()
        del b
    gc.collect()
    assert all(created)
    assert not any(f.alive for f in finalizers)
    # compared as multisets: malloc may give a freed body's address to a later one
    assert sorted(destroyed) == sorted(created), (len(destroyed), len(created))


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
