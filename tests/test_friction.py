"""The friction model and the parameterisation that adapts it."""

from __future__ import annotations

import numpy as np

from pinadapt import Robot
from pinadapt.control.friction import FrictionParameterization, friction_torque
from pinadapt.control.parameterization import BaseParameterization


def test_columns_reproduce_the_friction_torque_at_the_reference_velocity(
    planar_2r: Robot, rng: np.random.Generator
) -> None:
    """Y θ with friction parameters = rigid Y θ_b + τ_f(v), and split agrees with the call."""
    base = BaseParameterization(planar_2r)
    param = FrictionParameterization(base, smoothing=0.05)
    q, qdot, v, a = (rng.standard_normal(2) for _ in range(4))
    theta_b = base.true_parameters(planar_2r)
    viscous, coulomb = np.array([0.3, 0.1]), np.array([1.0, 0.4])
    theta = np.concatenate((theta_b, viscous, coulomb))
    Y = param(q, qdot, v, a)
    expected = base(q, qdot, v, a) @ theta_b + friction_torque(v, viscous, coulomb, 0.05)
    np.testing.assert_allclose(Y @ theta, expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(param.split(q, (qdot + v) / 2, (qdot - v) / 2, a), Y, atol=1e-12)


def test_names_and_true_parameters(planar_2r: Robot) -> None:
    """Two friction parameters per joint are appended by joint name; a robot has none."""
    base = BaseParameterization(planar_2r)
    param = FrictionParameterization(base)
    assert param.names[-4:] == (
        "joint1.viscous",
        "joint2.viscous",
        "joint1.coulomb",
        "joint2.coulomb",
    )
    truth = param.true_parameters(planar_2r)
    np.testing.assert_array_equal(truth[-4:], 0.0)
    with_friction = param.true_parameters(planar_2r, ([1, 2], [3, 4]))
    np.testing.assert_array_equal(with_friction[-4:], [1, 2, 3, 4])


def test_momentum_regressors_add_friction_at_the_measured_velocity(
    planar_2r: Robot, rng: np.random.Generator
) -> None:
    """Y_r θ = the rigid part's plus τ_f(q̇) (not at q̇_r); Y_p has no friction columns."""
    base = BaseParameterization(planar_2r)
    param = FrictionParameterization(base, smoothing=0.05)
    q, qdot = rng.standard_normal(2), rng.standard_normal(2)
    theta_b = base.true_parameters(planar_2r)
    viscous, coulomb = np.array([0.3, 0.1]), np.array([1.0, 0.4])
    theta = np.concatenate((theta_b, viscous, coulomb))
    rigid, terms = base.momentum_regressors(q, qdot), param.momentum_regressors(q, qdot)
    np.testing.assert_allclose(terms.momentum @ theta, rigid.momentum @ theta_b, atol=1e-14)
    np.testing.assert_array_equal(terms.momentum[:, len(theta_b) :], 0.0)
    expected = rigid.rest @ theta_b + friction_torque(qdot, viscous, coulomb, 0.05)
    np.testing.assert_allclose(terms.rest @ theta, expected, atol=1e-13)
    assert not hasattr(FrictionParameterization(_Bare(base)), "momentum_regressors")


class _Bare:
    """A parameterisation with only what the controller needs (no momentum regressors)."""

    def __init__(self, inner: BaseParameterization) -> None:
        self.names, self.nq, self.nv, self._inner = inner.names, inner.nq, inner.nv, inner

    def __call__(self, q: np.ndarray, qdot: np.ndarray, v: np.ndarray, a: np.ndarray):
        return self._inner(q, qdot, v, a)
