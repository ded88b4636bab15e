"""What the data identified: unexcited parameters are flagged; errors along excited directions."""

from __future__ import annotations

import numpy as np
import pytest

from _identification import clean_log
from pinadapt import Identification, Robot, identify
from pinadapt.identification import Log
from pinadapt.identification.diagnostics import POOR_SIGMA


@pytest.fixture(scope="module")
def still_elbow(planar_2r: Robot) -> Identification:
    """The 2R arm identified from a motion of its shoulder only (the elbow held at 0.4 rad)."""
    t = np.linspace(0.0, 6.0, 3001)
    q = np.column_stack([0.8 * np.sin(1.3 * t), np.full(t.size, 0.4)])
    qdot = np.column_stack([0.8 * 1.3 * np.cos(1.3 * t), np.zeros(t.size)])
    qddot = np.column_stack([-0.8 * 1.69 * np.sin(1.3 * t), np.zeros(t.size)])
    tau = np.array([planar_2r.inverse_dynamics(*s) for s in zip(q, qdot, qddot, strict=True)])
    log = Log(t, q, tau, qdot, planar_2r.joint_names, ((0, t.size),), "shoulder only")
    return identify(planar_2r, log, friction="viscous")


def test_a_joint_that_does_not_move_leaves_parameters_unexcited(
    still_elbow: Identification,
) -> None:
    """The elbow's viscous friction and some inertias are unexcited, hence poorly identified."""
    assessment = still_elbow.assessment
    excited = dict(zip(assessment.names, assessment.excited, strict=True))
    assert excited["joint2.viscous"] is False
    assert excited["joint1.viscous"] is True
    assert still_elbow.excitation.unexcited  # some base parameters too
    poor = set(still_elbow.poorly_identified)
    assert "joint2.viscous" in poor
    assert set(still_elbow.excitation.unexcited) <= poor


def test_well_excited_parameters_are_not_flagged(planar_2r: Robot) -> None:
    """On the designed motion with noise, parameters with a small deviation are not flagged."""
    log = clean_log(planar_2r, 10.0, viscous=0.3, torque_noise=0.01, seed=3)
    fit = identify(planar_2r, log, friction="viscous")
    sigma = np.array(list(fit.sigma.values()))
    for name, ok, s, size in zip(
        fit.names, fit.assessment.excited, sigma, fit.assessment.scales, strict=True
    ):
        assert (name in fit.poorly_identified) == (not ok or s > POOR_SIGMA * size)
    assert "joint1.viscous" not in fit.poorly_identified


def test_excited_error_measures_errors_along_excited_directions(
    still_elbow: Identification,
) -> None:
    """Zero at the estimate itself; a step along an excited direction is measured in sizes."""
    assert still_elbow.excited_error(still_elbow.theta) == 0.0
    excitation = still_elbow.excitation
    _, vectors = np.linalg.eigh(excitation.normalized)
    u = vectors[:, -1]  # the best-excited direction
    moved = still_elbow.theta.copy()
    moved[: u.size] += 0.03 * u * excitation.scales
    assert still_elbow.excited_error(moved) == pytest.approx(0.03)
