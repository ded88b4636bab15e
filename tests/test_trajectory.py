"""Desired trajectories: exact derivatives, constant postures, exciting sums of sines."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt import DimensionError, InvalidValueError, lesson
from pinadapt.control.trajectory import ConstantPosture, SumOfSines, Trajectory, TrajectoryPoint
from pinadapt.lesson.trajectory import LessonTrajectory

TIMES = np.linspace(0.0, 12.0, 37)
H = 1e-5


def _central(trajectory: Trajectory, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Central finite differences of q and qdot at ``t``."""
    ahead, behind = trajectory(t + H), trajectory(t - H)
    return (ahead.q - behind.q) / (2 * H), (ahead.qdot - behind.qdot) / (2 * H)


def _trajectories() -> list[Trajectory]:
    return [
        LessonTrajectory(),
        SumOfSines(
            [0.1, -0.2, 0.3],
            [[0.3, 0.1], [0.2, 0.05], [0.4, 0.0]],
            [[0.5, 1.7], [2.0, 0.3], [0.9, 1.1]],
        ),
        SumOfSines.exciting(np.zeros(4), [0.4, 0.3, 0.2, 0.1], harmonics=4, seed=3),
    ]


@pytest.mark.parametrize("trajectory", _trajectories(), ids=["lesson", "sines", "exciting"])
def test_derivatives_match_finite_differences(trajectory: Trajectory) -> None:
    """The velocity and acceleration equal central differences of q and q̇ at many times."""
    for t in TIMES:
        point = trajectory(float(t))
        dq, dqdot = _central(trajectory, float(t))
        np.testing.assert_allclose(point.qdot, dq, rtol=0, atol=1e-8)
        np.testing.assert_allclose(point.qddot, dqdot, rtol=0, atol=1e-8)


def test_lesson_trajectory_is_the_lessons() -> None:
    """LessonTrajectory gives the lesson's q_d = [0.6 sin 0.7t, 0.5 cos 0.5t] and derivatives."""
    trajectory = LessonTrajectory()
    assert trajectory.nv == 2
    assert isinstance(trajectory, Trajectory)
    for t in TIMES:
        point = trajectory(float(t))
        assert isinstance(point, TrajectoryPoint)
        np.testing.assert_array_equal(point.q, [0.6 * np.sin(0.7 * t), 0.5 * np.cos(0.5 * t)])
        expected = lesson.desired_trajectory(float(t))
        for got, want in zip(point, expected, strict=True):
            np.testing.assert_array_equal(got, want)
    start = trajectory(0.0)
    np.testing.assert_allclose(start.q, [0.0, 0.5])
    np.testing.assert_allclose(start.qdot, [0.42, 0.0])
    np.testing.assert_allclose(start.qddot, [0.0, -0.125])


def test_constant_posture_holds_still() -> None:
    """ConstantPosture returns the posture with zero velocity and acceleration at any time."""
    posture = ConstantPosture([0.3, -1.2, 2.0])
    assert posture.nv == 3
    assert isinstance(posture, Trajectory)
    for t in (0.0, 1.5, 1e6):
        point = posture(t)
        np.testing.assert_array_equal(point.q, [0.3, -1.2, 2.0])
        np.testing.assert_array_equal(point.qdot, np.zeros(3))
        np.testing.assert_array_equal(point.qddot, np.zeros(3))


def test_constant_posture_returns_copies() -> None:
    """Mutating a returned point does not change later ones."""
    posture = ConstantPosture([1.0, 2.0])
    point = posture(0.0)
    point.q[0] = 99.0
    point.qdot[0] = 99.0
    np.testing.assert_array_equal(posture(1.0).q, [1.0, 2.0])
    np.testing.assert_array_equal(posture(1.0).qdot, [0.0, 0.0])


def test_constant_posture_rejects_bad_input() -> None:
    """Non-finite or non-vector postures are rejected."""
    with pytest.raises(InvalidValueError):
        ConstantPosture([0.0, np.nan])
    with pytest.raises(DimensionError):
        ConstantPosture([[0.0, 1.0]])


def test_sum_of_sines_formula() -> None:
    """SumOfSines evaluates o + Σ A sin(ω t + φ) with its exact derivatives."""
    A = np.array([[0.3, 0.1], [0.2, 0.05]])
    w = np.array([[0.5, 1.7], [2.0, 3.0]])
    phi = np.array([[0.1, 0.2], [0.3, 0.4]])
    trajectory = SumOfSines([0.1, -0.2], A, w, phi)
    t = 0.77
    arg = w * t + phi
    point = trajectory(t)
    np.testing.assert_allclose(point.q, np.array([0.1, -0.2]) + np.sum(A * np.sin(arg), axis=1))
    np.testing.assert_allclose(point.qdot, np.sum(A * w * np.cos(arg), axis=1))
    np.testing.assert_allclose(point.qddot, -np.sum(A * w**2 * np.sin(arg), axis=1))


def test_sum_of_sines_one_harmonic_vector() -> None:
    """A size-nv amplitude vector means one harmonic per joint; frequencies broadcast."""
    trajectory = SumOfSines([0.0, 0.0], [0.5, 0.25], 2.0)
    assert trajectory.amplitudes.shape == (2, 1)
    np.testing.assert_allclose(trajectory(0.3).q, [0.5 * np.sin(0.6), 0.25 * np.sin(0.6)])


def test_sum_of_sines_rejects_bad_shapes_and_values() -> None:
    """Mismatched shapes raise DimensionError; non-finite values raise InvalidValueError."""
    with pytest.raises(DimensionError):
        SumOfSines([0.0, 0.0], [0.1, 0.2, 0.3], 1.0)
    with pytest.raises(DimensionError):
        SumOfSines([0.0, 0.0], [[0.1, 0.2], [0.3, 0.4]], [1.0, 2.0, 3.0])
    with pytest.raises(InvalidValueError):
        SumOfSines([0.0, 0.0], [0.1, np.inf], 1.0)
    with pytest.raises(InvalidValueError):
        SumOfSines([0.0, 0.0], [0.1, 0.2], [[1.0], [np.nan]])
    with pytest.raises(InvalidValueError):
        SumOfSines([0.0, np.nan], [0.1, 0.2], 1.0)


def test_exciting_stays_within_amplitude() -> None:
    """SumOfSines.exciting never leaves posture ± amplitude, and nearly reaches it."""
    posture = np.array([0.5, -1.0, 0.0, 2.0, 0.1])
    amplitude = np.array([0.4, 0.3, 0.0, 0.2, 0.05])
    trajectory = SumOfSines.exciting(posture, amplitude, base_frequency=0.6, harmonics=3, seed=7)
    times = np.linspace(0.0, 200.0, 40001)
    q = np.array([trajectory(float(t)).q for t in times])
    excursion = np.abs(q - posture)
    assert np.all(excursion <= amplitude + 1e-12)
    # The bound is the sum of the harmonics' amplitudes, so it is nearly reached.
    assert np.all(excursion.max(axis=0)[amplitude > 0] >= 0.5 * amplitude[amplitude > 0])
    np.testing.assert_array_equal(excursion[:, 2], 0.0)


def test_exciting_frequencies_and_seed() -> None:
    """`exciting` uses ω0 (1 + i/n) k and amplitudes ∝ 1/k; its phases depend only on the seed."""
    a = SumOfSines.exciting(np.zeros(2), 0.3, base_frequency=0.5, harmonics=3, seed=1)
    b = SumOfSines.exciting(np.zeros(2), 0.3, base_frequency=0.5, harmonics=3, seed=1)
    c = SumOfSines.exciting(np.zeros(2), 0.3, base_frequency=0.5, harmonics=3, seed=2)
    np.testing.assert_allclose(a.frequencies, [[0.5, 1.0, 1.5], [0.75, 1.5, 2.25]])
    np.testing.assert_allclose(a.amplitudes.sum(axis=1), [0.3, 0.3])
    np.testing.assert_allclose(a.amplitudes[0], 0.3 * np.array([1, 1 / 2, 1 / 3]) / (11 / 6))
    np.testing.assert_array_equal(a.phases, b.phases)
    assert not np.array_equal(a.phases, c.phases)


def test_exciting_rejects_bad_arguments() -> None:
    """Negative amplitude, non-positive frequency and zero harmonics are rejected."""
    with pytest.raises(InvalidValueError):
        SumOfSines.exciting(np.zeros(2), [-0.1, 0.2])
    with pytest.raises(InvalidValueError):
        SumOfSines.exciting(np.zeros(2), 0.2, base_frequency=0.0)
    with pytest.raises(InvalidValueError):
        SumOfSines.exciting(np.zeros(2), 0.2, harmonics=0)
    with pytest.raises(DimensionError):
        SumOfSines.exciting(np.zeros(2), [0.1, 0.2, 0.3])
