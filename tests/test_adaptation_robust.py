"""Robust modifications: leakage pulls toward the prior, a dead zone freezes small errors."""

from __future__ import annotations

import numpy as np

from pinadapt.control.adaptation import DeadZone, Gradient, LawInput, Leakage, make_law
from pinadapt.lesson.parameterization import LessonParameterization


def _inputs(s: np.ndarray) -> LawInput:
    param = LessonParameterization()
    q, qdot = np.array([0.2, 0.4]), np.array([0.3, -0.1])
    Y = param(q, qdot, qdot, np.zeros(2))
    return LawInput(0.0, q, qdot, s, Y, np.zeros(2), param)


def test_leakage_adds_minus_sigma_gamma_times_the_offset() -> None:
    """θ̂̇ = −Γ Yᵀs − σ Γ (θ̂ − θ0), with θ0 the given prior."""
    gamma = np.diag([2.0, 1.0, 1.5, 0.5, 0.5])
    prior = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    law = Leakage(Gradient(gamma), 0.1, prior)
    theta = prior + 1.0
    inputs = _inputs(np.array([0.01, -0.02]))
    update, _ = law.rates(inputs, theta, np.zeros(0))
    expected = -gamma @ (inputs.Y.T @ inputs.s) - 0.1 * gamma @ (theta - prior)
    np.testing.assert_allclose(update, expected, rtol=1e-14)


def test_leakage_prior_defaults_to_the_initial_estimate() -> None:
    """Without a prior, the leakage pulls toward θ̂(0)."""
    law = Leakage(Gradient(np.eye(5)), 1.0)
    theta0 = np.arange(5.0)
    law.initial_state(theta0, np.zeros(2), np.zeros(2), LessonParameterization())
    update, _ = law.rates(_inputs(np.zeros(2)), theta0 + 2.0, np.zeros(0))
    np.testing.assert_allclose(update, -2.0 * np.ones(5))


def test_dead_zone_freezes_inside_and_passes_outside() -> None:
    """‖s‖ ≤ δ gives θ̂̇ = 0; outside the zone the wrapped law runs unchanged."""
    inner = Gradient(np.eye(5))
    law = DeadZone(inner, 0.05)
    small, large = _inputs(np.array([0.03, 0.03])), _inputs(np.array([0.1, 0.0]))
    theta = np.ones(5)
    assert np.all(law.rates(small, theta, np.zeros(0))[0] == 0.0)
    np.testing.assert_array_equal(
        law.rates(large, theta, np.zeros(0))[0], inner.rates(large, theta, np.zeros(0))[0]
    )


def test_make_law_wraps_in_order_and_reports_settings() -> None:
    """make_law applies leakage then dead zone, and settings name both."""
    law = make_law("gradient", Gamma=1.0, leakage=0.2, dead_zone=0.01)
    assert isinstance(law, DeadZone)
    assert isinstance(law.law, Leakage)
    settings = law.settings()
    assert settings["law"] == "gradient"
    assert settings["leakage"] == 0.2
    assert settings["dead_zone"] == 0.01
