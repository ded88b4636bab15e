"""The Fourier-series trajectory: exact derivatives, rest conditions, TOML round trip, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pinadapt import ConfigError, DimensionError, InvalidValueError
from pinadapt.control.fourier import FourierTrajectory


def _random(rng: np.random.Generator, n: int = 3, k: int = 4) -> FourierTrajectory:
    return FourierTrajectory(
        rng.uniform(-1, 1, n), rng.standard_normal((n, k)), rng.standard_normal((n, k)), 0.7
    )


def test_derivatives_match_finite_differences(rng: np.random.Generator) -> None:
    """q̇ and q̈ are the central differences of q and q̇ (to the differences' accuracy)."""
    trajectory = _random(rng)
    h = 1e-5
    for t in rng.uniform(0, 20, 5):
        ahead, behind, here = trajectory(t + h), trajectory(t - h), trajectory(t)
        np.testing.assert_allclose((ahead.q - behind.q) / (2 * h), here.qdot, atol=1e-7)
        np.testing.assert_allclose((ahead.qdot - behind.qdot) / (2 * h), here.qddot, atol=1e-6)


def test_sample_matches_calls_and_is_periodic(rng: np.random.Generator) -> None:
    """sample() gives the same values as calls, and the motion repeats every period."""
    trajectory = _random(rng)
    times = np.array([0.0, 0.3, 4.1])
    q, qdot, qddot = trajectory.sample(times)
    for i, t in enumerate(times):
        point = trajectory(float(t))
        np.testing.assert_allclose(q[i], point.q, atol=1e-12)
        np.testing.assert_allclose(qdot[i], point.qdot, atol=1e-12)
        np.testing.assert_allclose(qddot[i], point.qddot, atol=1e-12)
        later = trajectory(float(t) + trajectory.period)
        np.testing.assert_allclose(later.q, point.q, atol=1e-9)


def test_rest_conditions() -> None:
    """Σ k a_k = 0 and Σ k² b_k = 0 mean zero velocity and acceleration at t = 0."""
    a = np.array([[-2.0, 1.0]])  # 1·(-2) + 2·1 = 0
    b = np.array([[-4.0, 1.0]])  # 1·(-4) + 4·1 = 0
    trajectory = FourierTrajectory([0.1], a, b, 1.0)
    assert trajectory.at_rest
    start = trajectory(0.0)
    np.testing.assert_allclose(start.qdot, 0.0, atol=1e-12)
    np.testing.assert_allclose(start.qddot, 0.0, atol=1e-12)
    assert not FourierTrajectory([0.1], [[1.0, 0.0]], [[0.0, 0.0]], 1.0).at_rest


def test_toml_round_trip(tmp_path: Path, rng: np.random.Generator) -> None:
    """write() then read() gives the same trajectory and design notes."""
    trajectory = _random(rng)
    trajectory.design.update({"converged": False, "condition_number": 12.5, "robot": 'a "b"'})
    path = trajectory.write(tmp_path / "t.toml")
    again = FourierTrajectory.read(path)
    np.testing.assert_array_equal(again.sin, trajectory.sin)
    np.testing.assert_array_equal(again.cos, trajectory.cos)
    np.testing.assert_array_equal(again.offset, trajectory.offset)
    assert again.base_frequency == trajectory.base_frequency
    assert again.design == trajectory.design


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("x = ", "invalid TOML"),
        ("[other]\n", "[trajectory]"),
        ('[trajectory]\nkind = "spline"\n', "unknown trajectory kind"),
        ("[trajectory]\nbase_frequency = 1.0\n", "missing"),
        (
            "[trajectory]\nbase_frequency = 1.0\noffset = [0.0]\nsin = [[1.0]]\ncos = [[1.0]]\n"
            "speed = 2\n",
            "unknown key",
        ),
        (
            "[trajectory]\nbase_frequency = -1.0\noffset = [0.0]\nsin = [[1.0]]\ncos = [[1.0]]\n",
            "base_frequency",
        ),
    ],
)
def test_bad_toml_is_a_config_error(text: str, fragment: str) -> None:
    """Malformed trajectory files raise ConfigError naming the problem."""
    with pytest.raises(ConfigError, match=fragment.replace("[", r"\[").replace("]", r"\]")):
        FourierTrajectory.from_toml(text)


def test_shapes_checked() -> None:
    """Coefficients must have one row per joint and equal shapes; values must be finite."""
    with pytest.raises(DimensionError):
        FourierTrajectory([0.0, 0.0], [[1.0]], [[1.0]], 1.0)
    with pytest.raises(DimensionError):
        FourierTrajectory([0.0], [[1.0, 2.0]], [[1.0]], 1.0)
    with pytest.raises(InvalidValueError):
        FourierTrajectory([0.0], [[np.nan]], [[1.0]], 1.0)


@pytest.mark.parametrize("harmonics", [0, 1, 6])
def test_the_compiled_form_is_the_series(harmonics: int) -> None:
    """The symbolic form (harmonics by recurrence) equals __call__ to rounding, ~1e-16 K ω t."""
    import casadi as ca

    rng = np.random.default_rng(harmonics)
    a, b = rng.normal(size=(2, 3, harmonics)) * 0.1
    trajectory = FourierTrajectory(rng.normal(size=3), a, b, 0.7)
    _, values, build = trajectory.symbolic()
    t, P = ca.SX.sym("t"), ca.SX.sym("P", values.size)
    desired = ca.Function("desired", [t, P], list(build(P)(t)))
    for time in (0.0, 0.37, 12.5, 250.0):
        point = trajectory(time)
        wanted = (point.q, point.qdot, point.qddot)
        for got, want in zip(desired(time, values), wanted, strict=True):
            scale = 1e-15 * max(harmonics, 1) * (1.0 + 0.7 * time) * (1.0 + np.abs(want))
            assert np.all(np.abs(np.array(got).ravel() - want) <= scale)
