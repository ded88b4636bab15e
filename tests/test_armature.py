"""Armature in the controller: the known rotor-inertia torque, and its adapting parameterisation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from _chains import random_state
from pinadapt import (
    BaseParameterization,
    FrictionParameterization,
    PayloadParameterization,
    Robot,
    StandardParameterization,
    UserBasisParameterization,
    point_mass,
)
from pinadapt.control.armature import ArmatureParameterization, armature_bounds, armature_gains


def _rnea(robot: Robot, q: np.ndarray, qdot: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``pin.rnea`` of the robot's model: the rigid bodies and the armature."""
    return np.array(pin.rnea(robot.model, robot.model.createData(), q, qdot, a))


def _torque(param: object, theta: np.ndarray, q, qdot, v, a) -> np.ndarray:
    """Y θ plus the parameterisation's known torque (what the controller applies)."""
    tau = param(q, qdot, v, a) @ theta  # type: ignore[operator]
    known = getattr(param, "known_torque", None)
    return tau if known is None else tau + known(q, qdot, v, a)


def _close(actual: np.ndarray, expected: np.ndarray, tolerance: float) -> None:
    np.testing.assert_allclose(actual, expected, rtol=tolerance, atol=tolerance)


def _with_armature(robot: Robot, armature: np.ndarray) -> Robot:
    """A copy of ``robot`` whose joints have this armature."""
    model = robot.model.copy()
    model.armature[:] = armature
    return Robot(model, name=robot.name, urdf=robot.urdf, source=robot.source)


def test_known_armature_completes_rnea(arm3: Robot, rng: np.random.Generator) -> None:
    """Base, standard and user-basis: Y θ_true + armature ⊙ a = pin.rnea (armature included)."""
    base = BaseParameterization(arm3)
    params = [
        base,
        StandardParameterization(arm3),
        UserBasisParameterization(base, 2.0 * np.eye(len(base.names))),
    ]
    for param in params:
        theta = param.true_parameters(arm3)
        np.testing.assert_allclose(param.known_armature, arm3.armature)
        for _ in range(3):
            q, qdot, _, a = random_state(arm3, rng)
            _close(_torque(param, theta, q, qdot, qdot, a), _rnea(arm3, q, qdot, a), 1e-11)
        np.testing.assert_allclose(param.known_torque(q, qdot, qdot, a), arm3.armature * a)


def test_no_armature_keeps_the_parameterisation_linear(panda: Robot) -> None:
    """A URDF arm (no armature) has no known torque: the compiled path is unchanged."""
    assert not hasattr(BaseParameterization(panda), "known_torque")
    assert not hasattr(StandardParameterization(panda), "known_torque")


def test_armature_columns_give_rnea_of_the_true_arm(arm3: Robot, rng: np.random.Generator) -> None:
    """[Y diag(a)] θ_true = pin.rnea of the true arm, whose armature is not the model's."""
    truth = _with_armature(arm3, [0.3, 0.05, 0.2])
    param = ArmatureParameterization(BaseParameterization(arm3))
    assert param.names[-3:] == ("j1.armature", "j2.armature", "j3.armature")
    assert not hasattr(param, "known_torque")  # the model's armature is adapted, not known
    theta = param.true_parameters(truth)
    np.testing.assert_allclose(theta[-3:], [0.3, 0.05, 0.2])
    for _ in range(3):
        q, qdot, v, a = random_state(arm3, rng)
        _close(_torque(param, theta, q, qdot, qdot, a), _rnea(truth, q, qdot, a), 1e-11)
        x, y = 0.5 * (qdot + v), 0.5 * (qdot - v)
        np.testing.assert_allclose(param.split(q, x, y, a), param(q, qdot, v, a), atol=1e-12)


def test_payload_and_friction_nest_with_armature(arm3: Robot, rng: np.random.Generator) -> None:
    """Payload, armature and friction: the nominal arm's known torque loses its armature."""
    payload = point_mass(0.7, "tool", (0.02, 0.01, 0.03))
    truth = _with_armature(arm3.with_payload(payload), [0.2, 0.2, 0.01])
    param = FrictionParameterization(
        ArmatureParameterization(PayloadParameterization(arm3, "tool"))
    )
    theta = param.true_parameters(truth, ([0.0] * 3, [0.0] * 3))
    assert param.rigid.bodies == (("payload at tool", slice(0, 10)),)  # type: ignore[attr-defined]
    for _ in range(3):
        q, qdot, _, a = random_state(arm3, rng)
        _close(_torque(param, theta, q, qdot, qdot, a), _rnea(truth, q, qdot, a), 1e-10)


def test_bounds_and_gains() -> None:
    """The armature's box is [0, inf); gains are 1 / mean(q̈²/K_D), floored at 1 % of the largest."""
    param = ArmatureParameterization(_TwoJoints())
    lower, upper = armature_bounds(param, [-1.0], [1.0])
    np.testing.assert_array_equal(lower, [-1.0, 0.0, 0.0])
    np.testing.assert_array_equal(upper, [1.0, np.inf, np.inf])
    gains = armature_gains([[1.0, 0.0], [-1.0, 0.0]], np.diag([2.0, 4.0]))
    np.testing.assert_allclose(gains, [2.0, 200.0])
    assert param.joint_names == ("joint1", "joint2")


class _TwoJoints:
    """A one-parameter parameterisation without a robot."""

    names = ("p",)
    nq = nv = 2

    def __call__(self, q, qdot, v, a):
        return np.ones((2, 1))

    def true_parameters(self, robot):
        return np.ones(1)


@pytest.mark.parametrize("adapted", [False, True])
def test_controller_adds_the_known_armature(arm3: Robot, adapted: bool) -> None:
    """SlotineLi's torque with θ = θ_true and s = 0 is pin.rnea at the reference motion."""
    from pinadapt import SlotineLi
    from pinadapt.control.trajectory import TrajectoryPoint

    base = BaseParameterization(arm3)
    param = ArmatureParameterization(base) if adapted else base
    controller = SlotineLi(param, Lambda=np.eye(3), K_D=np.eye(3), Gamma=np.eye(len(param.names)))
    q, qdot, qddot = (
        np.array([0.2, -0.4, 0.7]),
        np.array([0.3, 0.1, -0.2]),
        np.array([1.0, -2.0, 0.5]),
    )
    out = controller(q, qdot, TrajectoryPoint(q, qdot, qddot), param.true_parameters(arm3))
    np.testing.assert_allclose(out.tau, _rnea(arm3, q, qdot, qddot), rtol=1e-11, atol=1e-11)
