"""Torque limits: from the URDF, given per joint, and how the controller applies them."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt import Robot
from pinadapt.control.actuators import as_torque_limits, effort_limits, saturated_joints
from pinadapt.control.controller import SlotineLi
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.control.trajectory import TrajectoryPoint
from pinadapt.exceptions import InvalidValueError, UnknownNameError


def test_effort_limits_are_the_urdfs(panda: Robot) -> None:
    """Panda's limits are its URDF's effort values (87 N·m shoulder, 12 N·m wrist)."""
    np.testing.assert_array_equal(effort_limits(panda), [87, 87, 87, 87, 12, 12, 12])


def test_limits_by_name_number_and_list() -> None:
    """A mapping sets the named joints (others unlimited); a number sets every joint."""
    names = ("a", "b")
    np.testing.assert_array_equal(as_torque_limits({"b": 3}, names), [np.inf, 3.0])
    np.testing.assert_array_equal(as_torque_limits(2, names), [2.0, 2.0])
    np.testing.assert_array_equal(as_torque_limits([1, 4], names), [1.0, 4.0])


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), [1.0, 0.0]])
def test_non_positive_limits_are_refused(bad: object) -> None:
    """Zero, negative or NaN limits are one clear error."""
    with pytest.raises(InvalidValueError, match="must be > 0"):
        as_torque_limits(bad, ("a", "b"))


def test_unknown_joint_names_are_refused() -> None:
    """A limit for a joint the arm lacks lists the joints."""
    with pytest.raises(UnknownNameError, match="a, b"):
        as_torque_limits({"c": 1.0}, ("a", "b"))


def test_controller_saturates_and_hands_the_law_the_applied_torque(planar_2r: Robot) -> None:
    """|τ| never exceeds the limit, the law sees the saturated τ, and aware mode zeroes s."""
    param = BaseParameterization(planar_2r)
    kwargs = {"Lambda": 5.0, "K_D": 20.0, "Gamma": 1.0}
    plain = SlotineLi(param, **kwargs)
    limited = SlotineLi(param, torque_limits=[1.0, 100.0], **kwargs)
    aware = SlotineLi(param, torque_limits=[1.0, 100.0], saturation_aware=True, **kwargs)
    q, qdot, theta = np.array([0.3, -0.2]), np.array([0.5, 0.1]), np.ones(6)
    desired = TrajectoryPoint(np.zeros(2), np.zeros(2), np.zeros(2))
    free = plain(q, qdot, desired, theta)
    assert abs(free.tau[0]) > 1.0
    out = limited(q, qdot, desired, theta)
    np.testing.assert_allclose(out.tau, [np.sign(free.tau[0]), free.tau[1]])
    np.testing.assert_array_equal(out.law_input.tau, out.tau)
    np.testing.assert_array_equal(saturated_joints(out.tau, limited.torque_limits), [True, False])
    frozen = aware(q, qdot, desired, theta)
    np.testing.assert_array_equal(frozen.law_input.s, [0.0, out.s[1]])
    np.testing.assert_allclose(frozen.theta_hat_dot, -(out.law_input.Y[1] * out.s[1]))


def test_saturation_aware_needs_limits(planar_2r: Robot) -> None:
    """Saturation-aware adaptation without limits, or not a bool, is refused by name."""
    param = BaseParameterization(planar_2r)
    with pytest.raises(InvalidValueError, match=r"^'saturation_aware' needs torque_limits$"):
        SlotineLi(param, Lambda=5, K_D=20, Gamma=1, saturation_aware=True)
    with pytest.raises(
        InvalidValueError, match=r"^'saturation_aware' must be true or false, got 1$"
    ):
        SlotineLi(param, Lambda=5, K_D=20, Gamma=1, torque_limits=[1.0, 1.0], saturation_aware=1)  # type: ignore[arg-type]
