"""Robust modifications: leakage pulls toward the prior, a dead zone freezes small errors."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from pinadapt import Robot
from pinadapt.control.adaptation import (
    Composite,
    DeadZone,
    Gradient,
    LawInput,
    Leakage,
    NoAdaptation,
    make_law,
)
from pinadapt.control.parameterization import StandardParameterization
from pinadapt.exceptions import DimensionError, InvalidValueError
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


@pytest.mark.parametrize("modification", ["leakage", "dead zone"])
def test_modifications_are_the_wrapped_law_but_for_its_rates(
    planar_2r: Robot, modification: str
) -> None:
    """State, gain, V, projection, constraint, chart and options are the wrapped law's own."""
    param = StandardParameterization(planar_2r)
    inner = Composite(2.0, least_squares=True)
    law = Leakage(inner, 0.3) if modification == "leakage" else DeadZone(inner, 1e-3)
    law.bind(param)
    p, rng = len(param.names), np.random.default_rng(5)
    theta, truth = rng.normal(size=p), rng.normal(size=p)
    q, qdot = np.array([0.3, -0.2]), np.array([0.5, 1.0])
    z = law.initial_state(theta, q, qdot, param)
    np.testing.assert_array_equal(z, inner.initial_state(theta, q, qdot, param))
    assert law.state_size() == inner.state_size() == z.size
    z[z.size - p * p :] += 0.01 * rng.normal(size=p * p)  # R ≠ Γ⁻¹ and not quite symmetric
    np.testing.assert_array_equal(law.gain(theta, z), inner.gain(theta, z))
    assert law.lyapunov(theta, truth, z) == inner.lyapunov(theta, truth, z)
    update, at_lower, at_upper = rng.normal(size=p), np.arange(p) < 3, np.arange(p) == 4
    np.testing.assert_array_equal(
        law.project(update, at_lower, at_upper, z), inner.project(update, at_lower, at_upper, z)
    )
    np.testing.assert_array_equal(law.constrain(theta, z.copy()), inner.constrain(theta, z.copy()))
    rate = rng.normal(size=z.size)
    assert law.follow(theta, z, update, rate) is rate
    for got, want in zip(
        law.period_step(theta, z, update, rate, 1e-3),
        inner.period_step(theta, z, update, rate, 1e-3),
        strict=True,
    ):
        np.testing.assert_array_equal(got, want)
    assert law.estimate(theta, z) is theta
    assert (law.name, law.owns_estimate, law.kappa) == ("composite", False, inner.kappa)
    np.testing.assert_array_equal(copy.deepcopy(law).gain(theta, z), inner.gain(theta, z))
    Y = param(q, qdot, qdot, np.array([1.0, -2.0]))
    inputs = LawInput(0.0, q, qdot, np.array([0.4, -0.3]), Y, np.array([1.0, 2.0]), param)
    moved = theta + 0.5  # the leakage pulls back toward θ̂(0) = theta
    wrapped, plain = law.rates(inputs, moved, z), inner.rates(inputs, moved, z)
    leak = 0.3 * inner.gain(moved, z) @ (moved - theta) if modification == "leakage" else 0.0
    np.testing.assert_allclose(wrapped[0], plain[0] - leak, rtol=1e-12)
    np.testing.assert_array_equal(wrapped[1], plain[1])


def test_leakage_uses_the_wrapped_laws_gain_and_estimate() -> None:
    """Leakage subtracts σ G(θ̂) (θ̂ − θ0) with the law's own G, pulling to θ̂ before any prior."""
    theta, prior = np.arange(5.0), np.ones(5)
    inputs = _inputs(np.array([0.01, -0.02]))
    frozen = Leakage(NoAdaptation(), 2.0, prior)
    np.testing.assert_array_equal(frozen.rates(inputs, theta, np.zeros(0))[0], np.zeros(5))
    np.testing.assert_array_equal(
        DeadZone(NoAdaptation(), 0.1).gain(theta, np.zeros(0)), np.zeros((5, 5))
    )
    unset = Leakage(Gradient(np.eye(5)), 1.0)  # no prior and no initial_state yet: no pull
    np.testing.assert_array_equal(
        unset.rates(inputs, theta, np.zeros(0))[0], Gradient(np.eye(5)).rates(inputs, theta, ())[0]
    )


def test_dead_zone_boundary_and_refusals() -> None:
    """‖s‖ = δ exactly is inside the zone; a non-law, negative widths and bad priors are refused."""
    law = DeadZone(Gradient(np.eye(5)), 0.05)
    assert np.all(law.rates(_inputs(np.array([0.05, 0.0])), np.ones(5), np.zeros(0))[0] == 0.0)
    with pytest.raises(TypeError, match=r"^expected an AdaptationLaw, got float$"):
        DeadZone(1.0, 0.1)  # type: ignore[arg-type]
    with pytest.raises(InvalidValueError, match=r"^'dead zone' must be >= 0"):
        DeadZone(Gradient(1.0), -0.1)
    with pytest.raises(InvalidValueError, match=r"^'leakage' must be >= 0"):
        Leakage(Gradient(1.0), -0.1)
    with pytest.raises(DimensionError, match=r"^'leakage prior'"):
        Leakage(Gradient(1.0), 0.1, np.ones((2, 2)))
