"""Excitation diagnostics: the information matrix, the scale-aware criterion, windows, runs."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt import Robot
from pinadapt.control.information import (
    information,
    parameter_scales,
    regressor_stack,
    sample_weights,
)
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.control.trajectory import ConstantPosture, SumOfSines
from pinadapt.excitation.diagnostics import trajectory_excitation
from pinadapt.simulation.experiment import arm_experiment, exciting_amplitude, safe_posture


def test_information_is_the_weighted_sum(planar_2r: Robot, rng: np.random.Generator) -> None:
    """W = Σ w_k Y_kᵀ P Y_k, with trapezoid weights that integrate a line exactly."""
    param = BaseParameterization(planar_2r)
    q, qdot, qddot = (rng.standard_normal((5, 2)) for _ in range(3))
    stack = regressor_stack(planar_2r, param, q, qdot, qddot)
    t = np.array([0.0, 0.1, 0.3, 0.35, 1.0])
    w = sample_weights(t)
    assert w @ (2 * t + 1) == pytest.approx(2.0)
    P = np.diag([2.0, 0.5])
    expected = sum(
        w[k]
        * param(planar_2r.configuration(q[k]), qdot[k], qdot[k], qddot[k]).T
        @ P
        @ param(planar_2r.configuration(q[k]), qdot[k], qdot[k], qddot[k])
        for k in range(5)
    )
    np.testing.assert_allclose(information(stack, w, P), expected, rtol=1e-12)


def test_parameter_scales_follow_units(planar_2r: Robot) -> None:
    """σ = |θ0| + 1 % m L^k, k = 0, 1, 2 for masses, first moments and inertias."""
    names = ("link1.m", "link1.mx + 2·link2.m", "link2.Izz")
    sigma = parameter_scales(planar_2r, [0.0, 0.0, 0.0], names)
    assert sigma[1] / sigma[0] == pytest.approx(sigma[2] / sigma[1])
    assert sigma[0] == pytest.approx(0.01 * planar_2r.total_mass())


def test_holding_a_posture_excites_only_gravity(planar_2r: Robot) -> None:
    """Lesson Problem 3: a held posture excites only nv gravity combinations, no inertia."""
    ex = trajectory_excitation(planar_2r, ConstantPosture([0.3, -0.4]), 4.0)
    excited = [d for d in ex.directions if d.excited]
    assert len(excited) == planar_2r.nv
    for direction in excited:
        assert not any("Izz" in name for name in direction.names)
    # No single parameter can be told apart from the others: all are unexcited.
    assert set(ex.unexcited) == set(ex.names)
    assert ex.condition_number > 1e3 or ex.condition_number == float("inf")
    message = ex.warning()
    assert message is not None
    assert "6 of 6" in message


def test_summary_entry_and_report(planar_2r: Robot) -> None:
    """as_dict has the summary.json keys; the report lists every parameter."""
    trajectory = SumOfSines.exciting(safe_posture(planar_2r), exciting_amplitude(planar_2r))
    ex = trajectory_excitation(planar_2r, trajectory, 5.0, window_s=1.0)
    entry = ex.as_dict()
    assert set(entry) >= {
        "condition_number",
        "min_eigenvalue",
        "window_s",
        "min_window_eigenvalue",
        "unexcited",
    }
    assert entry["window_s"] == 1.0
    assert entry["min_window_eigenvalue"] <= entry["min_eigenvalue"] * (1 + 1e-9) * 5.0
    assert all(name in ex.report() for name in ex.names)
    assert ex.excited == tuple(s >= ex.threshold for s in ex.sensitivities)


def test_actual_motion_matches_the_desired_one(planar_2r: Robot) -> None:
    """Tracking a rest-to-rest motion from the truth, the actual motion excites as planned."""
    from pinadapt.excitation.cache import cached_design
    from pinadapt.excitation.diagnostics import result_excitation
    from pinadapt.simulation.experiment import DESIGN_PERIOD

    trajectory = cached_design(planar_2r, duration=DESIGN_PERIOD)
    setup = arm_experiment(planar_2r, t_final=3.0, trajectory=trajectory, prior="true")
    result = setup.run(log_every=5)
    actual = result_excitation(planar_2r, result)
    planned = trajectory_excitation(planar_2r, trajectory, float(result.t[-1]), sample_dt=0.005)
    np.testing.assert_allclose(actual.eigenvalues, planned.eigenvalues, rtol=0.05)
    assert actual.unexcited == planned.unexcited


def _shipped_ur5_design() -> object:
    """The UR5's shipped exciting trajectory (the default design's result)."""
    from pinadapt.control.fourier import FourierTrajectory
    from pinadapt.excitation.cache import SHIPPED

    [path] = SHIPPED.glob("ur5-*.toml")
    return FourierTrajectory.read(path)


def test_designed_motion_advice_sorts_weak_from_confounded(ur5: Robot) -> None:
    """A designed motion's warning names the weak (faster motion) and confounded (richer) ones."""
    ex = trajectory_excitation(ur5, _shipped_ur5_design(), 10.0)  # type: ignore[arg-type]
    weak = ex.weak
    confounded = [n for n in ex.unexcited if n not in weak]
    assert weak  # the UR5's design leaves both kinds
    assert confounded
    alone = dict(zip(ex.names, np.diag(ex.normalized), strict=True))
    assert set(weak) <= set(ex.unexcited)
    assert all(alone[n] < ex.threshold <= alone[m] for n in weak for m in confounded)
    message = ex.warning(designed=True)
    assert message is not None
    assert "pinadapt excite" not in message  # the motion is already designed
    assert f"{len(weak)} are weak even on their own ({weak[0].split(' ')[0]}" in message
    assert "--velocity-scale" in message
    assert f"only together with others ({confounded[0].split(' ')[0]}" in message
    assert "--duration or more --harmonics" in message
    assert "design an exciting motion with 'pinadapt excite'" in (ex.warning() or "")


def test_report_values_line_up(planar_2r: Robot) -> None:
    """The report's four figures start in one column, whatever the window's length."""
    trajectory = SumOfSines.exciting(safe_posture(planar_2r), exciting_amplitude(planar_2r))
    report = trajectory_excitation(planar_2r, trajectory, 10.0).report()
    lines = report.splitlines()[:4]
    assert lines[2].startswith("smallest in 2 s windows ")
    starts = {len(x) - len(x[26:].lstrip()) for x in lines}
    assert starts == {26}
    assert all(x[25] == " " != x[26] for x in lines)
