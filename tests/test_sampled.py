"""The sampled-data loop: whole numbers of steps per period, and the lesson's Problem 6."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pinadapt import lesson_experiment
from pinadapt.control.controller import SlotineLi
from pinadapt.control.digital import Sampling
from pinadapt.exceptions import DivergenceError, InvalidValueError
from pinadapt.simulation.sampled import steps_per_period

pytestmark = pytest.mark.slow  # whole runs of the sampled loop


def _lesson(scale: float, period: float, t_final: float) -> object:
    """The lesson's experiment with Γ = scale x the lesson's, sampled at period h."""
    base = lesson_experiment(t_final=t_final)
    c = base.controller
    controller = SlotineLi(
        c.parameterization,
        Lambda=c.Lambda,
        K_D=c.K_D,
        Gamma=scale * c.Gamma,
        lower=c.lower,
        upper=c.upper,
    )
    return dataclasses.replace(base, controller=controller, sampling=Sampling(1.0 / period))


def test_steps_per_period() -> None:
    """A period of m plant steps gives m; anything else names both numbers."""
    assert steps_per_period(0.004, 0.001) == 4
    with pytest.raises(InvalidValueError, match=r"0\.0025 s .* dt = 0\.001 s"):
        steps_per_period(0.0025, 0.001)


def test_problem_6_large_gain_loses_tracking_at_a_long_period() -> None:
    """At h = 20 ms, Γ x 1e5 tracks 10x worse than Γ x 1e4, while at h = 1 ms it tracks best."""

    def after(scale: float, period: float) -> float:
        summary = _lesson(scale, period, 8.0).run(lyapunov=False).summary  # type: ignore[attr-defined]
        return float(np.linalg.norm(summary.rms_after))

    moderate, large = after(1e4, 0.02), after(1e5, 0.02)
    assert large > 10.0 * moderate
    assert after(1e5, 0.001) < moderate


def test_problem_6_large_gain_diverges_where_a_small_one_stays_bounded() -> None:
    """At h = 40 ms the lesson's Γ stays bounded but Γ x 100 diverges (DivergenceError)."""
    _lesson(1.0, 0.04, 4.0).run(lyapunov=False)  # type: ignore[attr-defined]
    with pytest.raises(DivergenceError) as caught:
        _lesson(100.0, 0.04, 4.0).run(lyapunov=False)  # type: ignore[attr-defined]
    assert caught.value.partial is not None


def test_continuous_joints_measured_and_filtered(kinova: object) -> None:
    """On an arm with continuous joints the sampled loop measures angles and logs them."""
    from pinadapt import arm_experiment
    from pinadapt.simulation.hardware import LoopOptions

    options = LoopOptions(control_rate=500.0, position_noise=1e-4, velocity_filter=40.0)
    ex = arm_experiment(kinova, t_final=0.05, trajectory="sines", loop=options)  # type: ignore[arg-type]
    result = ex.run()
    assert result.q_measured is not None
    assert result.qdot_measured is not None
    # at the control instants (every second step) the reading is q plus the 1e-4 rad noise
    instants = slice(0, None, 2)
    assert np.max(np.abs(result.q_measured[instants] - result.q[instants])) < 1e-3
    assert np.all(np.isfinite(result.qdot_measured))
    assert np.any(result.qdot_measured != 0.0)
    assert result.summary.control_period == pytest.approx(0.002)
    # The measurements close the table: qMeasured1..n, then qdotMeasured1..n.
    columns = result.columns()
    n = result.nv
    names = [f"qMeasured{i + 1}" for i in range(n)] + [f"qdotMeasured{i + 1}" for i in range(n)]
    assert list(columns)[-2 * n :] == names
    for i in range(n):
        np.testing.assert_array_equal(columns[f"qMeasured{i + 1}"], result.q_measured[:, i])
        np.testing.assert_array_equal(columns[f"qdotMeasured{i + 1}"], result.qdot_measured[:, i])


def test_a_blown_estimate_is_named_at_its_control_instant() -> None:
    """An enormous Γ without a box: the sampled loop reports θ̂ (checked right after its update)."""
    base = lesson_experiment(t_final=0.5)
    c = base.controller
    controller = SlotineLi(c.parameterization, Lambda=c.Lambda, K_D=c.K_D, Gamma=1e14 * c.Gamma)
    ex = dataclasses.replace(base, controller=controller, sampling=Sampling(1000.0))
    with pytest.raises(DivergenceError) as caught:
        ex.run(lyapunov=False)  # type: ignore[attr-defined]
    assert caught.value.quantity == "theta_hat"
    assert caught.value.time == pytest.approx(round(caught.value.time, 3))  # a control instant
    assert "theta_hat exploded" in str(caught.value)


def test_measured_rows_are_the_readings_of_the_last_control_instant(kinova: object) -> None:
    """With a measured velocity (no filter), row k logs the readings of the last instant <= t_k."""
    from pinadapt import arm_experiment
    from pinadapt.simulation.hardware import LoopOptions, with_loop

    options = LoopOptions(control_rate=500.0, position_noise=1e-9, velocity_filter=None)
    ex = with_loop(arm_experiment(kinova, t_final=0.02, trajectory="sines"), options)  # type: ignore[arg-type]
    result = ex.run()
    assert result.qdot_measured is not None
    assert result.q_measured is not None
    held = np.arange(result.t.size) // 2 * 2  # dt = 1 ms, a control period of 2 steps
    np.testing.assert_array_equal(result.qdot_measured, result.qdot[held])
    np.testing.assert_allclose(result.q_measured, result.q[held], atol=1e-8)
