"""Parameterisations: base, standard and lesson regressors agree on the torque they describe."""

from __future__ import annotations

import numpy as np
import pytest

from _chains import random_state, reference_dynamics
from pinadapt import PinadaptError, Robot, lesson, point_mass
from pinadapt.control.parameterization import (
    BaseParameterization,
    Parameterization,
    StandardParameterization,
)
from pinadapt.lesson.parameterization import LessonParameterization


def _torque_scale(*torques: np.ndarray) -> float:
    return max(1.0, max(float(np.max(np.abs(t))) for t in torques))


def test_regressors_agree_on_planar_2r(planar_2r: Robot, rng: np.random.Generator) -> None:
    """Y θ of the lesson's, the base and the standard regressor equal M a + C(q, q̇) v + g."""
    base = BaseParameterization(planar_2r)
    standard = StandardParameterization(planar_2r)
    closed = LessonParameterization()
    theta_b = base.true_parameters(planar_2r)
    pi = standard.true_parameters(planar_2r)
    for _ in range(25):
        q, qdot, v, a = random_state(planar_2r, rng)
        M, C, g = reference_dynamics(planar_2r.model, q, qdot)
        expected = M @ a + C @ v + g
        by_lesson = closed(q, qdot, v, a) @ lesson.THETA_NOMINAL
        by_base = base(q, qdot, v, a) @ theta_b
        by_standard = standard(q, qdot, v, a) @ pi
        scale = _torque_scale(expected)
        for torque in (by_lesson, by_base, by_standard):
            np.testing.assert_allclose(torque, expected, rtol=0, atol=1e-10 * scale)


def test_lesson_coordinates_of_planar_2r(planar_2r: Robot) -> None:
    """The planar 2R URDF is the lesson's nominal arm: L π = θ_nominal."""
    np.testing.assert_allclose(
        LessonParameterization().true_parameters(planar_2r), lesson.THETA_NOMINAL, atol=1e-12
    )


def test_shapes_and_names(planar_2r: Robot, panda: Robot) -> None:
    """Each regressor has nv rows and one column per name; Protocol membership holds."""
    state = (np.zeros(2), np.ones(2), np.ones(2), np.ones(2))
    closed = LessonParameterization()
    assert closed.names == lesson.PARAMETER_NAMES
    assert (closed.nq, closed.nv) == (2, 2)
    assert closed(*state).shape == (2, 5)
    base = BaseParameterization(planar_2r)
    assert base(*state).shape == (2, len(base.names)) == (2, 6)
    standard = StandardParameterization(planar_2r)
    assert standard(*state).shape == (2, 20)
    assert standard.names == planar_2r.parameter_names
    panda_base = BaseParameterization(panda)
    assert (panda_base.nq, panda_base.nv) == (panda.nq, panda.nv)
    assert len(panda_base.names) == 43
    for parameterization in (closed, base, standard, panda_base):
        assert isinstance(parameterization, Parameterization)


def test_base_regressor_reproduces_standard(panda: Robot, rng: np.random.Generator) -> None:
    """On the Panda, Y_b θ_b = Y π (the base parameters lose nothing the torque sees)."""
    base = BaseParameterization(panda)
    standard = StandardParameterization(panda)
    theta_b, pi = base.true_parameters(panda), standard.true_parameters(panda)
    for _ in range(10):
        q, qdot, v, a = random_state(panda, rng)
        by_standard = standard(q, qdot, v, a) @ pi
        by_base = base(q, qdot, v, a) @ theta_b
        np.testing.assert_allclose(
            by_base, by_standard, rtol=0, atol=1e-9 * _torque_scale(by_standard)
        )


def test_base_parameters_of_a_payload_robot(planar_2r: Robot, rng: np.random.Generator) -> None:
    """true_parameters of a robot carrying a payload describe that robot's torque."""
    loaded = planar_2r.with_payload(point_mass(0.5, "tip"))
    base = BaseParameterization(planar_2r)
    theta_loaded = base.true_parameters(loaded)
    assert not np.allclose(theta_loaded, base.true_parameters(planar_2r))
    for _ in range(5):
        q, qdot, v, a = random_state(planar_2r, rng)
        M, C, g = reference_dynamics(loaded.model, q, qdot)
        expected = M @ a + C @ v + g
        np.testing.assert_allclose(
            base(q, qdot, v, a) @ theta_loaded, expected, atol=1e-10 * _torque_scale(expected)
        )


def test_lesson_parameterization_rejects_other_arms(panda: Robot) -> None:
    """The lesson's θ describes only a 2-joint arm: other arms raise PinadaptError."""
    with pytest.raises(PinadaptError, match="2-joint"):
        LessonParameterization().true_parameters(panda)


def test_user_basis_is_the_published_a1_to_a4(planar_2r: Robot) -> None:
    """The horizontal 2R in Slotine & Li's a1..a4: same torques, true values, matrix or function."""
    from pinadapt import BaseParameterization, UserBasisParameterization

    robot = Robot.from_example("planar_2r", gravity=[0.0, 0.0, 0.0])
    base = BaseParameterization(robot)
    l1 = float(robot.model.jointPlacements[2].translation[0])
    names = robot.parameter_names

    def a(pi: np.ndarray) -> list[float]:
        p = dict(zip(names, pi, strict=True))
        return [
            p["link1.Izz"] + p["link2.Izz"] + l1**2 * p["link2.m"],
            p["link2.Izz"],
            l1 * p["link2.mx"],
            l1 * p["link2.my"],
        ]

    user = UserBasisParameterization(base, a, names=["a1", "a2", "a3", "a4"])
    theta_u = user.true_parameters(robot)
    np.testing.assert_allclose(theta_u, a(robot.standard_parameters().values), atol=1e-12)
    np.testing.assert_allclose(theta_u, [3.0, 0.7, 0.8, 0.0], atol=1e-12)  # the lesson's arm
    rng = np.random.default_rng(1)
    q, qdot, v, acc = (rng.standard_normal(2) for _ in range(4))
    np.testing.assert_allclose(
        user(q, qdot, v, acc) @ theta_u,
        base(q, qdot, v, acc) @ base.true_parameters(robot),
        atol=1e-12,
    )
    same = UserBasisParameterization(base, user.T)
    np.testing.assert_allclose(same.true_parameters(robot), theta_u, atol=1e-12)
    assert same.names == ("a1", "a2", "a3", "a4")


def test_user_basis_rejects_bad_bases(planar_2r: Robot) -> None:
    """A singular or wrongly sized T, or a non-linear function, is refused with a clear error."""
    from pinadapt import (
        BaseParameterization,
        DimensionError,
        InvalidValueError,
        UserBasisParameterization,
    )

    base = BaseParameterization(planar_2r)
    r = len(base.names)
    with pytest.raises(DimensionError):
        UserBasisParameterization(base, np.eye(r + 1))
    with pytest.raises(InvalidValueError, match="invertible"):
        UserBasisParameterization(base, np.zeros((r, r)))
    with pytest.raises(InvalidValueError, match="linear"):
        UserBasisParameterization(base, lambda pi: base.base.K @ pi + 1.0)


def _momentum_form_reference(robot: Robot, q: np.ndarray, qdot: np.ndarray) -> tuple:
    """M(q) q̇ and g − Cᵀ(q, q̇) q̇ straight from Pinocchio."""
    M, C, g = reference_dynamics(robot.model, q, qdot)
    return M @ qdot, g - C.T @ qdot


@pytest.mark.parametrize("name", ["planar_2r", "panda", "kinova"])
def test_momentum_regressors_in_every_coordinates(
    name: str, request: pytest.FixtureRequest, rng: np.random.Generator
) -> None:
    """Standard, base and user-basis momentum regressors give M q̇ and g − Cᵀq̇ exactly."""
    from pinadapt import UserBasisParameterization

    robot: Robot = request.getfixturevalue(name)
    base = BaseParameterization(robot)
    rank = len(base.names)
    T = np.eye(rank) + 0.3 * np.random.default_rng(4).standard_normal((rank, rank))
    for param in (StandardParameterization(robot), base, UserBasisParameterization(base, T)):
        theta = param.true_parameters(robot)
        for _ in range(3):
            q, qdot, _, _ = random_state(robot, rng)
            momentum, rest = _momentum_form_reference(robot, q, qdot)
            terms = param.momentum_regressors(q, qdot)
            assert terms.momentum_known is None
            assert terms.rest_known is None
            scale = _torque_scale(momentum, rest)
            np.testing.assert_allclose(terms.momentum @ theta, momentum, atol=1e-11 * scale)
            np.testing.assert_allclose(terms.rest @ theta, rest, atol=1e-11 * scale)


def test_lesson_momentum_regressors_are_its_closed_form(
    planar_2r: Robot, rng: np.random.Generator
) -> None:
    """The lesson's closed-form Y_p θ and Y_r θ equal Pinocchio's M q̇ and g − Cᵀq̇."""
    closed = LessonParameterization()
    theta = closed.true_parameters(planar_2r)
    for _ in range(10):
        q, qdot, _, _ = random_state(planar_2r, rng)
        momentum, rest = _momentum_form_reference(planar_2r, q, qdot)
        terms = closed.momentum_regressors(q, qdot)
        np.testing.assert_allclose(terms.momentum @ theta, momentum, atol=1e-12)
        np.testing.assert_allclose(terms.rest @ theta, rest, atol=1e-12)
