"""The identification model: rows against pin.rnea, the momentum identity, absorbed terms."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from _identification import with_armature
from pinadapt import BaseParameters, Robot, UnknownNameError
from pinadapt.control.friction import friction_torque
from pinadapt.identification import IdentificationModel


@pytest.fixture(scope="module")
def panda_model(panda: Robot) -> IdentificationModel:
    """The Panda's model with every term."""
    return IdentificationModel(panda, friction="both", offset=True, armature=True, smoothing=0.02)


def test_rows_times_parameters_is_rnea_with_armature_and_friction(
    panda: Robot, panda_model: IdentificationModel, rng: np.random.Generator
) -> None:
    """Y θ equals pin.rnea of a model with armature, plus friction and offset."""
    truth_robot = with_armature(panda, 0.05)
    theta = panda_model.true_parameters(truth_robot)
    b = panda_model.n_base
    viscous, coulomb, offset = rng.uniform(0.1, 1, 7), rng.uniform(0.1, 1, 7), rng.normal(0, 1, 7)
    for k, (kind, j) in enumerate(panda_model.terms):
        values = {"viscous": viscous, "coulomb": coulomb, "offset": offset}
        if kind in values:
            theta[b + k] = values[kind][j]
    q, qdot, qddot = (rng.standard_normal((5, 7)) for _ in range(3))
    data = truth_robot.model.createData()
    expected = np.array(
        [pin.rnea(truth_robot.model, data, *s) for s in zip(q, qdot, qddot, strict=True)]
    )
    expected += friction_torque(qdot, viscous, coulomb, 0.02) + offset
    np.testing.assert_allclose(panda_model.torque(theta, q, qdot, qddot), expected, atol=1e-10)


def test_momentum_identity(panda: Robot, panda_model: IdentificationModel) -> None:
    """d/dt (Y_p θ) + Y_r θ = Y θ along a smooth motion (no acceleration in Y_p, Y_r)."""
    t = np.linspace(0.0, 1.0, 1001)
    w = np.linspace(0.5, 1.7, 7)
    q, qdot = np.sin(np.outer(t, w)), np.cos(np.outer(t, w)) * w
    qddot = -np.sin(np.outer(t, w)) * w**2
    theta = panda_model.true_parameters(with_armature(panda, 0.05))
    theta[panda_model.n_base :] += 0.3  # every term present
    Y_p, Y_r = panda_model.rigid_momentum_rows(q, qdot)
    b = panda_model.n_base
    momentum, rest = Y_p @ theta[:b], Y_r @ theta[:b]
    pairs = panda_model.momentum_term_signals(qdot)
    for k, ((_, j), (p, r)) in enumerate(zip(panda_model.terms, pairs, strict=True)):
        momentum[:, j] += p * theta[b + k]
        rest[:, j] += r * theta[b + k]
    left = np.gradient(momentum, t[1], axis=0, edge_order=2) + rest
    right = panda_model.torque(theta, q, qdot, qddot)
    np.testing.assert_allclose(left[2:-2], right[2:-2], atol=1e-5 * np.abs(right).max())


def test_base_is_the_controllers(panda: Robot, panda_model: IdentificationModel) -> None:
    """The base parameters are those of BaseParameters.from_robot, then the named terms."""
    base = BaseParameters.from_robot(panda)
    assert panda_model.names[: base.rank] == base.names
    assert panda_model.names[base.rank] == "panda_joint1.viscous"
    assert "panda_joint3.armature" in panda_model.names


def test_terms_in_the_span_of_the_base_are_absorbed(
    panda: Robot, planar_2r: Robot, panda_model: IdentificationModel
) -> None:
    """Armatures of the first joints regroup with link inertias; the names say where."""
    assert list(panda_model.absorbed) == ["panda_joint1.armature", "panda_joint2.armature"]
    into = panda_model.absorbed["panda_joint1.armature"]
    assert [panda_model.names[i] for i in np.flatnonzero(into)] == [
        "panda_link1.Izz + panda_link2.Iyy"
    ]
    assert list(IdentificationModel(planar_2r, armature=True).absorbed) == ["joint1.armature"]
    # The absorbed armature lands in the base parameter: the torques still match.
    rotor = with_armature(planar_2r, 0.05)
    model = IdentificationModel(planar_2r, armature=True)
    q, v, a = np.ones((1, 2)), np.ones((1, 2)), np.full((1, 2), 2.0)
    expected = pin.rnea(rotor.model, rotor.model.createData(), q[0], v[0], a[0])
    np.testing.assert_allclose(model.torque(model.true_parameters(rotor), q, v, a)[0], expected)


def test_parameterization_call_matches_rows(
    panda_model: IdentificationModel, rng: np.random.Generator
) -> None:
    """As a Parameterization, Y(q, q̇, q̇, q̈) is the model's row."""
    q, v, a = (rng.standard_normal(7) for _ in range(3))
    np.testing.assert_allclose(
        panda_model(q, v, v, a), panda_model.rows(q[None], v[None], a[None])[0]
    )


def test_unknown_friction_model(planar_2r: Robot) -> None:
    """An unknown friction model is refused with the valid ones and the closest."""
    with pytest.raises(UnknownNameError) as caught:
        IdentificationModel(planar_2r, friction="viscus")
    assert str(caught.value) == (
        "no friction model 'viscus' (did you mean 'viscous'?); friction models are: none, "
        "viscous, coulomb, both"
    )
