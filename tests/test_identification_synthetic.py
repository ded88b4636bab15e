"""Synthetic logs: jittered times, noise levels, and torques that are pin.rnea with armature."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from _identification import design, with_armature
from pinadapt import Robot
from pinadapt.control.friction import friction_torque
from pinadapt.identification import Sampling, synthetic_log


def test_times_jitter_within_bounds(planar_2r: Robot) -> None:
    """Steps stay within ±30 % of 1 ms and the log spans the duration."""
    log = synthetic_log(planar_2r, design(planar_2r), 2.0, Sampling(jitter=0.3, seed=4))
    steps = np.diff(log.t)
    assert steps.min() >= 0.7e-3 - 1e-12
    assert steps.max() <= 1.3e-3 + 1e-12
    assert log.t[-1] > 2.0 - 1.3e-3
    assert log.qdot is None


def test_torques_are_rnea_with_armature_friction_and_offset(planar_2r: Robot) -> None:
    """Noise-free torques equal pin.rnea of the model with armature, plus friction and offset."""
    log = synthetic_log(
        planar_2r,
        design(planar_2r),
        1.0,
        Sampling(velocities=True),
        viscous=0.5,
        coulomb=0.3,
        armature=0.05,
        offset=[0.1, -0.1],
    )
    rotor = with_armature(planar_2r, 0.05)
    trajectory = design(planar_2r)
    data = rotor.model.createData()
    for k in (0, 123, log.samples - 1):
        point = trajectory(float(log.t[k]))
        expected = pin.rnea(rotor.model, data, point.q, point.qdot, point.qddot)
        expected += friction_torque(point.qdot, 0.5, 0.3, 0.01) + np.array([0.1, -0.1])
        np.testing.assert_allclose(log.tau[k], expected, atol=1e-12)
        np.testing.assert_allclose(log.q[k], point.q)


def test_noise_levels(planar_2r: Robot) -> None:
    """Position and torque noise have the asked deviations."""
    clean = synthetic_log(planar_2r, design(planar_2r), 4.0, Sampling(seed=9))
    noisy = synthetic_log(
        planar_2r,
        design(planar_2r),
        4.0,
        Sampling(seed=9, position_noise=1e-4, torque_noise=0.05),
    )
    np.testing.assert_allclose(np.std(noisy.q - clean.q, axis=0), 1e-4, rtol=0.05)
    np.testing.assert_allclose(np.std(noisy.tau - clean.tau, axis=0), 0.05, rtol=0.05)
