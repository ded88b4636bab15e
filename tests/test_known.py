"""Known torques: an identified model's friction, armature and offset added to a regressor."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pinadapt import Robot
from pinadapt.control.known import KnownTorque
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.exceptions import DimensionError


def test_known_terms_complete_the_inverse_dynamics(planar_2r: Robot) -> None:
    """Y θ + b equals rnea with armature, plus viscous, tanh Coulomb and offset, at q̇_r, q̈_r."""
    base = BaseParameterization(planar_2r)
    known = KnownTorque(
        base, viscous=[0.3, 0.1], coulomb=[0.2, 0.4], smoothing=[0.05, 0.02],
        armature=[0.05, 0.02], offset=[0.1, -0.2],
    )  # fmt: skip
    rng = np.random.default_rng(4)
    q, v, a = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
    model = pin.Model(planar_2r.model)
    model.armature[:] = [0.05, 0.02]
    expected = pin.rnea(model, model.createData(), q, v, a)
    expected += np.array([0.3, 0.1]) * v + np.array([0.2, 0.4]) * np.tanh(v / [0.05, 0.02])
    expected += np.array([0.1, -0.2])
    theta = base.true_parameters(planar_2r)
    tau = known(q, v, v, a) @ theta + known.known_torque(q, v, v, a)
    np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12)
    assert known.names == base.names
    np.testing.assert_array_equal(known.true_parameters(planar_2r), theta)


def test_a_term_per_joint_or_none(planar_2r: Robot) -> None:
    """Terms left out add nothing; a term of the wrong size is refused with its shape."""
    base = BaseParameterization(planar_2r)
    bare = KnownTorque(base)
    q = np.array([0.1, 0.2])
    np.testing.assert_array_equal(bare.known_torque(q, q, q, q), np.zeros(2))
    with pytest.raises(DimensionError, match="viscous"):
        KnownTorque(base, viscous=[0.1, 0.2, 0.3])
