"""The deployable controller in C: DigitalController(backend="compiled") is the Python step."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from pinadapt import DigitalController, Robot, Sampling, arm_experiment
from pinadapt.control.adaptation.options import LawOptions
from pinadapt.exceptions import BackendError, InvalidValueError
from pinadapt.simulation.experiment import Experiment
from pinadapt.simulation.options import LoopOptions

pytestmark = pytest.mark.slow  # compiles the engine and compares 2000-10000 periods per case

pytest.importorskip("casadi")

LAWS = {
    "gradient": LawOptions(),
    "composite": LawOptions(law="composite"),
    "bregman_payload": LawOptions(law="bregman", adapt="payload"),
    "none": LawOptions(law="none"),
    "leakage_dead_zone": LawOptions(leakage=0.1, dead_zone=0.01),
}
SAMPLINGS = {
    "measured_velocity": Sampling(1000.0),
    "filter": Sampling(1000.0, velocity_filter=50.0),
    "rk4_delay_first_order": Sampling(
        1000.0, update="rk4", delay=True, velocity_filter=40.0, filter_order=1
    ),
}


def _setup(robot: Robot, law: str, *, limits: bool = False) -> Experiment:
    loop = LoopOptions(control_rate=1000.0, torque_limits="urdf", saturation_aware=True)
    return arm_experiment(
        robot, t_final=1.0, payload=1.0, law=LAWS[law], trajectory="sines",
        loop=loop if limits else None,
    )  # fmt: skip


def _readings(robot: Robot, trajectory: Any, steps: int) -> list[tuple[float, Any, Any]]:
    """Measured configurations near the motion (with noise) and velocities, every 1 ms."""
    rng = np.random.default_rng(0)
    out = []
    for k in range(steps):
        t = 1e-3 * k
        desired = trajectory(t)
        offset = 0.01 * np.sin(3.0 * t + np.arange(robot.nv))
        angles = desired.q + offset + 1e-4 * rng.standard_normal(robot.nv)
        velocity = desired.qdot + 0.05 * np.cos(2.0 * t + np.arange(robot.nv))
        out.append((t, robot.configuration(angles), velocity))
    return out


def _run_both(ex: Experiment, sampling: Sampling, steps: int) -> tuple[Any, Any, float]:
    """Both backends over ``steps`` readings.

    Returns the controllers and the largest torque difference relative to the largest torque.
    """
    robot = ex.robot
    assert robot is not None
    compiled = DigitalController(
        ex.controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=sampling,
        backend="compiled",
    )  # fmt: skip
    python = DigitalController(
        ex.controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=sampling
    )
    assert compiled.backend == "compiled"
    worst = scale = 0.0
    filtered = sampling.velocity_filter is not None
    for t, q, qdot in _readings(robot, ex.trajectory, steps):
        args = (t, q) if filtered else (t, q, qdot)
        a, b = compiled.step(*args), python.step(*args)
        worst, scale = (
            max(worst, float(np.max(np.abs(a - b)))),
            max(scale, float(np.max(np.abs(b)))),
        )
    return compiled, python, worst / scale


@pytest.mark.parametrize("sampling", list(SAMPLINGS))
@pytest.mark.parametrize("law", list(LAWS))
def test_the_compiled_step_is_the_python_step(planar_2r: Robot, law: str, sampling: str) -> None:
    """Every law with each sampling on the 2R, 2000 periods: torques and estimate to 1e-12."""
    compiled, python, difference = _run_both(_setup(planar_2r, law), SAMPLINGS[sampling], 2000)
    assert difference <= 1e-12
    scale = float(np.max(np.abs(python.theta_hat)))
    np.testing.assert_allclose(compiled.theta_hat, python.theta_hat, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize(
    "law",
    [
        "gradient",
        "leakage_dead_zone",
        pytest.param("bregman_payload", marks=pytest.mark.slow),  # 10⁴ Python steps: ~10 s
    ],
)
def test_ten_thousand_periods_with_filter_delay_and_limits(planar_2r: Robot, law: str) -> None:
    """10⁴ periods with the URDF's torque limits, saturation-aware, RK4, delay: to 1e-12."""
    ex = _setup(planar_2r, law, limits=True)
    _, _, difference = _run_both(ex, SAMPLINGS["rk4_delay_first_order"], 10_000)
    assert difference <= 1e-12


@pytest.mark.slow  # 10⁴ Python composite steps take about 10 s
@pytest.mark.parametrize("sampling", ["filter", "measured_velocity"])
def test_ten_thousand_composite_periods(planar_2r: Robot, sampling: str) -> None:
    """The composite law over 10⁴ periods, filtered or measured velocity: torques to 1e-12.

    The readings are not a closed loop, and the estimate runs along faces of its box: the
    active set of the projection must be the same in both (the blocking multiplier exactly 0).
    """
    _, _, difference = _run_both(_setup(planar_2r, "composite"), SAMPLINGS[sampling], 10_000)
    assert difference <= 1e-12


def test_the_state_reads_back_as_the_python_controllers(planar_2r: Robot) -> None:
    """theta_hat, law_state, velocity, command, applied and the sample's state, from C."""
    ex = _setup(planar_2r, "composite")
    compiled, python, _ = _run_both(ex, SAMPLINGS["rk4_delay_first_order"], 50)
    for name in ("theta_hat", "law_state", "velocity", "command", "applied", "sample_state"):
        np.testing.assert_allclose(
            getattr(compiled, name), getattr(python, name), rtol=1e-12, atol=1e-14, err_msg=name
        )
    np.testing.assert_allclose(compiled.sample_applied, python.sample_applied, rtol=1e-12)
    assert compiled.last is None


def test_reset_repeats_a_run_exactly(planar_2r: Robot) -> None:
    """After reset() the compiled controller repeats its torques bit for bit."""
    ex = _setup(planar_2r, "gradient")
    robot = ex.robot
    assert robot is not None
    d = DigitalController(
        ex.controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=SAMPLINGS["filter"],
        backend="compiled",
    )  # fmt: skip
    readings = _readings(robot, ex.trajectory, 30)
    first = [d.step(t, q) for t, q, _ in readings]
    d.reset()
    again = [d.step(t, q) for t, q, _ in readings]
    np.testing.assert_array_equal(np.array(first), np.array(again))
    assert d.velocity.shape == (robot.nv,)


def test_the_velocity_is_checked_as_in_python(planar_2r: Robot) -> None:
    """A velocity with a filter, or none without one, is refused; so is a wrong q."""
    ex = _setup(planar_2r, "gradient")
    for sampling, args in (
        (SAMPLINGS["filter"], (np.zeros(2),)),
        (SAMPLINGS["measured_velocity"], ()),
    ):
        d = DigitalController(
            ex.controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=sampling,
            backend="compiled",
        )  # fmt: skip
        with pytest.raises(InvalidValueError, match="qdot_measured"):
            d.step(0.0, np.zeros(2), *args)
    with pytest.raises(Exception, match="q_measured"):
        d.step(0.0, np.zeros(3), np.zeros(2))


def test_the_leakage_prior_is_set_as_the_python_step_sets_it(planar_2r: Robot) -> None:
    """A leakage without a prior takes θ̂(0) at the first step, on the law object too."""
    ex = _setup(planar_2r, "leakage_dead_zone")
    law = ex.controller.law.law  # DeadZone(Leakage(Gradient))
    assert law.prior is None
    d = DigitalController(
        ex.controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=SAMPLINGS["filter"],
        backend="compiled",
    )  # fmt: skip
    d.step(0.0, np.zeros(2))
    np.testing.assert_array_equal(law.prior, ex.controller.clip(np.asarray(ex.theta_hat0)))


def test_auto_says_why_it_runs_python(planar_2r: Robot) -> None:
    """A law without a compiled form: auto runs Python with the reason; compiled refuses."""
    from pinadapt.control.adaptation import Gradient
    from pinadapt.control.controller import SlotineLi

    class _Custom(Gradient):
        """The gradient law with its own rates: no compiled form."""

        def rates(self, inputs, theta_hat, state):  # type: ignore[no-untyped-def]
            return super().rates(inputs, theta_hat, state)

    ex = _setup(planar_2r, "gradient")
    old = ex.controller
    controller = SlotineLi(
        old.parameterization, Lambda=old.Lambda, K_D=old.K_D, law=_Custom(old.Gamma)
    )
    auto = DigitalController(
        controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=SAMPLINGS["filter"],
        backend="auto",
    )  # fmt: skip
    assert auto.backend == "python"
    assert "overrides rates" in (auto.backend_reason or "")
    with pytest.raises(BackendError, match="overrides rates"):
        DigitalController(
            controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=SAMPLINGS["filter"],
            backend="compiled",
        )  # fmt: skip


def test_an_inconsistent_bregman_prior_is_named(planar_2r: Robot) -> None:
    """The compiled step refuses a prior body that is not physical, naming it as Python does."""
    from pinadapt.exceptions import InertiaError

    ex = _setup(planar_2r, "bregman_payload")
    bad = np.asarray(ex.theta_hat0, dtype=float).copy()
    bad[0] = -1.0  # a negative mass
    d = DigitalController(
        ex.controller, ex.trajectory, theta_hat0=bad, sampling=SAMPLINGS["filter"],
        backend="compiled",
    )  # fmt: skip
    with pytest.raises(InertiaError, match="payload"):
        d.step(0.0, np.zeros(2))
