"""The deployable controller: discrete update, delay, reset, and what it refuses."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt import Robot, lesson_experiment
from pinadapt.control.adaptation import Composite
from pinadapt.control.controller import SlotineLi
from pinadapt.control.digital import DigitalController, Sampling
from pinadapt.exceptions import InvalidValueError


def _digital(**sampling: object) -> DigitalController:
    ex = lesson_experiment()
    return DigitalController(
        ex.controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=Sampling(100.0, **sampling)
    )


def test_euler_step_is_the_lessons_problem_6_update() -> None:
    """θ̂₁ = θ̂₀ - hΓYᵀs at the first reading, and τ is the controller's at that reading."""
    d = _digital()
    q, qdot = np.array([0.1, 0.4]), np.array([0.2, -0.1])
    theta0 = d.theta_hat.copy()
    tau = d.step(0.0, q, qdot)
    out = d.controller(q, qdot, d.trajectory(0.0), theta0)
    np.testing.assert_array_equal(tau, out.tau)
    expected = d.controller.clip(theta0 - 0.01 * d.controller.Gamma @ out.law_input.Y.T @ out.s)
    np.testing.assert_allclose(d.theta_hat, expected, rtol=1e-14)


def test_rk4_equals_euler_for_the_gradient_law() -> None:
    """The gradient rate does not depend on θ̂, so RK4 over a held period is Euler."""
    a, b = _digital(), _digital(update="rk4")
    q, qdot = np.array([0.1, 0.4]), np.array([0.2, -0.1])
    a.step(0.0, q, qdot)
    b.step(0.0, q, qdot)
    np.testing.assert_allclose(a.theta_hat, b.theta_hat, rtol=1e-14)


def test_rk4_differs_for_composite_least_squares() -> None:
    """With a state-dependent law RK4 and Euler give different estimates."""
    ex = lesson_experiment()
    c = ex.controller
    controller = SlotineLi(
        c.parameterization,
        Lambda=c.Lambda,
        K_D=c.K_D,
        law=Composite(c.Gamma, kappa=5.0, change_threshold=0.0),  # no restarts at 50 Hz
    )
    ds = [
        DigitalController(controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=s)
        for s in (Sampling(50.0), Sampling(50.0, update="rk4"))
    ]
    for k in range(5):
        for d in ds:
            d.step(0.02 * k, np.array([0.1, 0.4 + 0.01 * k]), np.array([0.2, -0.1]))
    assert not np.allclose(ds[0].theta_hat, ds[1].theta_hat, rtol=1e-9, atol=0)


def test_a_period_of_least_squares_never_overshoots_the_prediction_fit(planar_2r: Robot) -> None:
    """With a wide-open gain one period moves θ̂ toward the fit of the filtered torques, not past.

    The state of just after a restart (P large, the filters full): with s = 0 the update is the
    prediction term alone, and V_θ in the gain after the period must not rise.
    """
    from pinadapt import BaseParameterization, SumOfSines
    from pinadapt.control.adaptation.composite import momentum_form

    param = BaseParameterization(planar_2r)
    law = Composite(1e4, kappa=100.0)
    controller = SlotineLi(param, Lambda=10.0, K_D=5.0, law=law)
    trajectory = SumOfSines.exciting([0.3, 0.4], 0.3)
    digital = DigitalController(
        controller, trajectory, theta_hat0=np.zeros(len(param.names)), sampling=Sampling(1000.0)
    )
    point = trajectory(0.3)
    q, qdot = point.q, point.qdot  # on the trajectory: s = 0
    rng = np.random.default_rng(3)
    truth = param.true_parameters(planar_2r)
    theta0 = truth + 0.2 * np.abs(truth) * rng.standard_normal(truth.size)
    state = law.initial_state(theta0, q, qdot, param)
    filt_p, filt_r, tau_f, _, _ = law._split(state)  # K = 2 stages
    filt_r[..., :-1] = 20.0 * rng.standard_normal(filt_r[..., :-1].shape)  # filters full
    np.testing.assert_array_equal(filt_p[1], momentum_form(param, q, qdot)[0])
    Y_f = law.filter_rate * (filt_p[0] - filt_p[1]) + filt_r[1]  # W[Y_p] = W²[Y_p] = Y_p
    tau_f[1] = Y_f[:, :-1] @ truth + Y_f[:, -1]  # the filtered torques of the true arm
    digital.theta_hat, digital.law_state = theta0.copy(), state
    digital.step(0.3, q, qdot)
    R_after = law._split(digital.law_state)[3]
    before, after = theta0 - truth, digital.theta_hat - truth
    assert after @ R_after @ after <= before @ R_after @ before
    assert np.linalg.norm(after) < np.linalg.norm(before)


def test_delay_applies_the_previous_command() -> None:
    """With a delay the first torque is zero and each later one is the previous command."""
    d = _digital(delay=True)
    q, qdot = np.array([0.1, 0.4]), np.array([0.2, -0.1])
    np.testing.assert_array_equal(d.step(0.0, q, qdot), [0.0, 0.0])
    first = d.command.copy()
    np.testing.assert_array_equal(d.step(0.01, q, qdot), first)


def test_reset_repeats_a_run_exactly() -> None:
    """After reset the same readings give the same torques (filters and estimate restart)."""
    d = _digital(velocity_filter=20.0)
    readings = [np.array([0.1 + 0.001 * k, 0.4]) for k in range(20)]
    first = [d.step(0.01 * k, q) for k, q in enumerate(readings)]
    d.reset()
    again = [d.step(0.01 * k, q) for k, q in enumerate(readings)]
    np.testing.assert_array_equal(np.array(first), np.array(again))


def test_velocity_is_required_exactly_without_a_filter() -> None:
    """Without a filter a velocity is needed; with one, a velocity is refused."""
    with pytest.raises(InvalidValueError, match="needed"):
        _digital().step(0.0, np.zeros(2))
    with pytest.raises(InvalidValueError, match="not used"):
        _digital(velocity_filter=10.0).step(0.0, np.zeros(2), np.zeros(2))


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"rate": -5.0}, "must be > 0"),
        ({"rate": 100.0, "update": "midpoint"}, "euler, rk4"),
        ({"rate": 100.0, "velocity_filter": 60.0}, "Nyquist"),
    ],
)
def test_bad_sampling_is_refused(options: dict[str, object], match: str) -> None:
    """Non-positive rates, unknown updates and cut-offs above Nyquist are refused."""
    with pytest.raises(InvalidValueError, match=match):
        Sampling(**options)  # type: ignore[arg-type]
