"""Body(model=...): the fiber model (default) and the elastic model (fbf_body_def.model,
elastic_modulus, poisson_ratio), converted by the package and validated by the library."""

from __future__ import annotations

import numpy as np
import pytest

import fiberfluid as ff
from test_reference import assert_identical, state

SPHERE = ff.Mesh.icosphere(1, 1.0)


def hung_positions(**fields) -> np.ndarray:
    with ff.Body(SPHERE, **fields) as b:
        b.fix(b.rest_positions[:, 2] >= 0.8)
        b.set_acceleration([0, 0, -10])
        b.step(2)
        return b.positions


def elastic_in_this_build() -> bool:
    """False while the library refuses the elastic model as a whole ("not in this build")."""
    try:
        ff.Body(SPHERE, model="elastic", elastic_modulus=3.25).close()
    except ff.UnsupportedError as e:
        if "not in this build" in e.message:
            return False
        raise
    return True


def test_model_enum_mirrors_the_header():
    assert [(m.name, int(m)) for m in ff.Model] == [("FIBERS", 0), ("ELASTIC", 1)]
    assert ff.Model.coerce("Elastic", "model") is ff.Model.ELASTIC


@pytest.mark.parametrize("model", ["fibers", "FIBERS", ff.Model.FIBERS, 0])
def test_fibers_is_the_default(model):
    """model="fibers" (any spelling) is the default; the elastic fields are not read by it."""
    default = hung_positions()
    assert np.array_equal(hung_positions(model=model), default)
    assert np.array_equal(hung_positions(model=model, elastic_modulus=-1, poisson_ratio=0.3), default)


@pytest.mark.parametrize(
    "fields, exc, words",
    [
        ({"model": "solid"}, ValueError, "model: 'solid' is not one of 'fibers', 'elastic'"),
        ({"model": 2}, ValueError, "model: 2 is not a fiberfluid.Model value"),
        ({"model": 1.0}, TypeError, "model must be a fiberfluid.Model"),
        ({"model": "elastic", "elastic_modulus": "3"}, TypeError, "elastic_modulus must be a real number"),
        ({"model": "elastic", "poisson_ratio": None}, TypeError, "poisson_ratio must be a real number"),
    ],
)
def test_conversion_errors(fields, exc, words):
    with pytest.raises(exc, match=words.replace("(", r"\(").replace(")", r"\)")):
        ff.Body(SPHERE, **fields)


@pytest.mark.parametrize(
    "fields, exc, words",
    [
        ({"elastic_modulus": -2.5}, ff.InvalidArgumentError, "elastic_modulus = -2.5: must be > 0"),
        ({"elastic_modulus": 0}, ff.InvalidArgumentError, "elastic_modulus = 0: must be > 0"),
        ({"elastic_modulus": float("nan")}, ff.NotFiniteError, "not finite"),
        ({"poisson_ratio": 0.3}, ff.UnsupportedError, "poisson_ratio = 0.3: the elastic model takes 0.5 only"),
        ({"mode": "nonlinear"}, ff.UnsupportedError, 'mode="linear"'),
        ({"solver": "block"}, ff.UnsupportedError, 'solver="dense_lu"'),
    ],
)
def test_library_messages(fields, exc, words):
    """The values reach the def (the library's message quotes them) and its refusals come back
    as the status's exception with the library's message."""
    with pytest.raises(exc) as info:
        ff.Body(SPHERE, **{"model": "elastic", "elastic_modulus": 3.25, **fields})
    assert words in info.value.message


def test_elastic_equals_the_c_library(run_case):
    """ref_driver's "elastic" case through the package: the same doubles, displacements too."""
    if not elastic_in_this_build():
        pytest.skip("the library refuses the elastic model (not in this build yet)")
    mesh = ff.Mesh.icosphere(2, 1.0)
    with ff.Body(mesh, young=3.0, surface_tension=0.0, density=1.0, model="elastic",
                 elastic_modulus=32.5, poisson_ratio=0.5) as body:
        body.fix(mesh.positions[:, 2] >= 0.8)
        body.set_acceleration([0, 0, -1])
        body.step(3)
        out = state(body)
        out["displacements"] = body.displacements.reshape(-1)
        body.set_force(7, [0.03, 0, -0.05])
        body.step(2)
        out.update(state(body, "second_"))
    assert_identical(out, run_case("elastic"))
    with ff.Body(mesh, young=32.5, surface_tension=0.0, density=1.0) as fibers:  # Y = E
        fibers.fix(mesh.positions[:, 2] >= 0.8)
        fibers.set_acceleration([0, 0, -1])
        fibers.step(3)
        assert not np.allclose(fibers.displacements.reshape(-1), out["displacements"])
