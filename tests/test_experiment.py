"""Ready-made experiments: the lesson reproduced, Lyapunov decrease, payloads on real arms."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from pinadapt import InvalidValueError, Robot, UnknownLinkError, UnknownNameError, lesson
from pinadapt.control.adaptation.options import LawOptions
from pinadapt.control.fourier import FourierTrajectory
from pinadapt.lesson.experiment import (
    PHYSICAL_LOWER,
    PHYSICAL_UPPER,
    lesson_experiment,
    physical_lesson_experiment,
)
from pinadapt.lesson.parameterization import LessonParameterization
from pinadapt.model.payload import PayloadWarning
from pinadapt.scenario import experiment_options
from pinadapt.simulation.experiment import Experiment, arm_experiment, law_for_loop, safe_posture
from pinadapt.simulation.loop import SimulationResult
from pinadapt.simulation.options import LoopOptions, PayloadOptions, PriorOptions

pytestmark = pytest.mark.slow  # builds and runs whole experiments on the example arms

REFERENCE = Path(__file__).parent / "data" / "lesson_reference.csv"


def _reference() -> tuple[list[str], np.ndarray]:
    names = REFERENCE.read_text(encoding="utf-8").splitlines()[0].split(",")
    return names, np.loadtxt(REFERENCE, delimiter=",", skiprows=1)


def _rows_at(t: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Indices of ``times`` in ``t`` (exact matches; every reference time must be found)."""
    index = np.searchsorted(t, times)
    assert np.all(index < t.size)
    np.testing.assert_allclose(t[index], times, rtol=0, atol=1e-12)
    return index


@pytest.fixture(scope="module")
def lesson_run() -> SimulationResult:
    """The lesson's experiment, run through the API."""
    return lesson_experiment().run()


def test_lesson_summary_reproduced(lesson_run: SimulationResult) -> None:
    """RMS errors before/after the payload and the final θ̂ are the lesson's (5e-9)."""
    s = lesson_run.summary
    np.testing.assert_allclose(s.rms_before, [0.07659287, 0.10478526], rtol=0, atol=5e-9)
    np.testing.assert_allclose(s.rms_after, [0.09032047, 0.03652955], rtol=0, atol=5e-9)
    np.testing.assert_allclose(
        s.theta_hat_final,
        [2.86763614, 0.78465019, 0.64761741, 12.15703803, 3.16982684],
        rtol=0,
        atol=5e-9,
    )
    assert s.final_error_norm == pytest.approx(0.08866793744874837, abs=1e-9)
    assert s.steps == 8000
    assert s.payload_time == 3.0
    assert s.t_final == pytest.approx(8.0)


def test_lesson_initial_torque(lesson_run: SimulationResult) -> None:
    """τ(0) = [29.575, 42.5375] (the lesson's Problem 4)."""
    np.testing.assert_allclose(lesson_run.tau[0], [29.575, 42.5375], rtol=0, atol=1e-12)


def test_lesson_time_series_matches_reference(lesson_run: SimulationResult) -> None:
    """Every column of every reference row is reproduced within 1e-9 (rows matched by t)."""
    names, reference = _reference()
    got_names, rows = lesson_run.table(lyapunov=False)
    assert got_names == names
    assert reference.shape == (401, 21)
    index = _rows_at(rows[:, 0], reference[:, 0])
    assert index[-1] == rows.shape[0] - 1 == 8000
    np.testing.assert_allclose(rows[index], reference, rtol=0, atol=1e-9)


def test_lesson_experiment_setup() -> None:
    """lesson_experiment carries the lesson's data; options change duration, step and payload."""
    ex = lesson_experiment()
    assert isinstance(ex, Experiment)
    assert ex.steps == 8000
    assert ex.dt == lesson.DT
    assert ex.t_final == lesson.T_FINAL
    np.testing.assert_array_equal(ex.theta_hat0, lesson.THETA_HAT_0)
    np.testing.assert_array_equal(ex.controller.lower, lesson.THETA_MIN)
    np.testing.assert_array_equal(ex.controller.upper, lesson.THETA_MAX)
    np.testing.assert_array_equal(ex.lesson_map, np.eye(5))
    assert ex.plant.event_times == (3.0,)
    assert lesson_experiment(payload=False).plant.event_times == ()
    assert lesson_experiment(t_final=2.0, dt=2e-3).steps == 1000
    with pytest.raises(InvalidValueError):
        lesson_experiment(t_final=0.0)
    with pytest.raises(InvalidValueError):
        lesson_experiment(dt=-1.0)


def test_lyapunov_decreases_on_the_lesson() -> None:
    """With constant true θ, V never rises (1e-9), although the projection is active."""
    ex = lesson_experiment(payload=False)
    result = ex.run()
    assert np.all(np.isfinite(result.lyapunov))
    assert np.max(np.diff(result.lyapunov)) <= 1e-9
    assert result.summary.lyapunov_max_rise is not None
    assert result.summary.lyapunov_max_rise <= 1e-9
    # The projection really acts here: θ̂2 and θ̂3 sit on their lower bounds for a while ...
    at_lower = np.sum(result.theta_hat <= ex.controller.lower, axis=0)
    assert at_lower[1] > 100
    assert at_lower[2] > 100
    # ... while the truth is inside the box, which is what keeps dV <= 0.
    assert np.all(lesson.THETA_MIN < lesson.THETA_NOMINAL)
    assert np.all(lesson.THETA_NOMINAL < lesson.THETA_MAX)


def test_lyapunov_jump_is_excluded_at_the_payload(lesson_run: SimulationResult) -> None:
    """With the lesson's step, V jumps at 3 s but the summary's max rise ignores that step."""
    V = lesson_run.lyapunov
    jump = np.diff(V)[2999]
    assert jump > 1e-3
    rise = lesson_run.summary.lyapunov_max_rise
    assert rise is not None
    assert rise <= 1e-9


def test_lyapunov_decreases_on_the_physical_2r() -> None:
    """On the URDF 2R through Pinocchio in base parameters, V never rises (1e-9)."""
    ex = physical_lesson_experiment(payload=False)
    result = ex.run()
    assert np.all(np.isfinite(result.lyapunov))
    assert np.max(np.diff(result.lyapunov)) <= 1e-9
    truth = result.theta_true[0]
    assert np.all((truth > PHYSICAL_LOWER) & (truth < PHYSICAL_UPPER))


def test_lyapunov_decreases_on_the_panda(panda: Robot) -> None:
    """On the Panda (43 base parameters, θ̂(0) = 0.8 × nominal), V never rises (1e-9)."""
    result = arm_experiment(
        panda, t_final=1.0, trajectory="sines", prior=PriorOptions(initial_scale=0.8)
    ).run()
    assert np.all(np.isfinite(result.lyapunov))
    assert result.lyapunov[-1] < result.lyapunov[0]
    assert np.max(np.diff(result.lyapunov)) <= 1e-9


def test_physical_lesson_map(planar_2r: Robot) -> None:
    """The physical replay's T maps base parameters to the lesson's θ and fits its θ̂(0)."""
    ex = physical_lesson_experiment()
    T = ex.lesson_map
    assert T is not None
    assert T.shape == (5, 6)
    truth = ex.plant.true_parameters(0.0, ex.controller.parameterization)
    np.testing.assert_allclose(T @ truth, lesson.THETA_NOMINAL, atol=1e-12)
    np.testing.assert_allclose(
        LessonParameterization().true_parameters(planar_2r), T @ truth, atol=1e-12
    )
    fit = T @ ex.theta_hat0
    np.testing.assert_allclose(fit[[0, 2, 3]], lesson.THETA_HAT_0[[0, 2, 3]], atol=1e-12)
    assert np.all(np.linalg.eigvalsh(ex.controller.Gamma) > 0)
    assert ex.payload is not None
    assert ex.payload.time == 3.0
    assert ex.payload.payload.mass == 0.5


def test_panda_learns_a_payload(panda: Robot) -> None:
    """A 1 kg offset payload at 2 s (from the truth): adapting tracks it better than not."""
    settings = {
        "t_final": 4.0,
        "payload_mass": 1.0,
        "payload_com": (0.05, 0.0, 0.08),
        "payload_time": 2.0,
        "prior": "true",
        "trajectory": "sines",
    }
    ex = arm_experiment(panda, **experiment_options(settings))
    assert ex.payload is not None
    assert ex.payload.payload.link == panda.end_link == "panda_hand"
    result = ex.run()
    fixed = arm_experiment(panda, **experiment_options({**settings, "law": "none"})).run()
    assert result.summary.rms_after is not None
    assert fixed.summary.rms_after is not None
    assert np.max(result.summary.rms_before) < np.max(result.summary.rms_after)  # it disturbs
    assert np.linalg.norm(result.summary.rms_after) < 0.5 * np.linalg.norm(fixed.summary.rms_after)
    assert np.all(result.theta_hat >= ex.controller.lower)
    assert np.all(result.theta_hat <= ex.controller.upper)


def test_continuous_joints_stay_normalised(kinova: Robot) -> None:
    """A run on the Kinova keeps each continuous joint's (cos, sin) at unit norm."""
    result = arm_experiment(kinova, t_final=0.5, trajectory="sines").run()
    continuous = [joint for joint in kinova.joints if joint.kind == "continuous"]
    assert len(continuous) == 3
    assert result.q_final.shape == (kinova.nq,)
    for joint in continuous:
        pair = result.q_final[joint.idx_q : joint.idx_q + 2]
        assert abs(float(np.linalg.norm(pair)) - 1.0) <= 1e-12
    assert np.all(np.abs(result.q[:, [j.idx_v for j in continuous]]) <= np.pi)
    np.testing.assert_allclose(kinova.angles(result.q_final), result.q[-1], atol=1e-12)


def test_arm_experiment_defaults_and_checks(ur5: Robot) -> None:
    """arm_experiment's defaults (payload, wrong θ̂(0) in the box, designed motion), checks."""
    ex = arm_experiment(ur5, t_final=2.0, payload=1.0)
    assert ex.payload is not None
    assert ex.payload.time == pytest.approx(0.8)
    assert ex.payload.payload.link == ur5.end_link == "wrist_3_link"
    assert np.all(ex.controller.lower < ex.theta_hat0)
    assert np.all(ex.theta_hat0 < ex.controller.upper)
    nominal = ex.controller.parameterization.true_parameters(ur5)
    wrong = np.abs(ex.theta_hat0 - nominal) > 0.1 * np.abs(nominal)
    assert np.mean(wrong[np.abs(nominal) > 1e-6]) > 0.5  # the default prior is not the truth
    assert isinstance(ex.trajectory, FourierTrajectory)
    assert ex.trajectory.at_rest
    truth = arm_experiment(ur5, t_final=1.0, prior="true", trajectory="sines")
    np.testing.assert_array_equal(truth.theta_hat0, nominal)
    scaled = arm_experiment(
        ur5, t_final=1.0, trajectory="sines", prior=PriorOptions(initial_scale=0.8)
    )
    np.testing.assert_allclose(scaled.theta_hat0, 0.8 * nominal)
    posture = safe_posture(ur5)
    assert np.all(np.abs(truth.trajectory(1.234).q - posture) <= 0.4 + 1e-12)
    assert arm_experiment(ur5, t_final=1.0).payload is None
    assert arm_experiment(ur5, t_final=1.0, payload=0.0).payload is None
    with pytest.raises(InvalidValueError):
        arm_experiment(ur5, t_final=1.0, payload=PayloadOptions(mass=1.0, time=2.0))
    with pytest.raises(InvalidValueError):
        arm_experiment(ur5, t_final=1.0, payload=-1.0)
    with pytest.raises(InvalidValueError):
        arm_experiment(ur5, t_final=-1.0)
    with pytest.raises(UnknownLinkError):
        arm_experiment(ur5, t_final=1.0, payload=PayloadOptions(mass=1.0, link="no_such_link"))
    with pytest.raises(UnknownNameError, match="perturbed"):
        arm_experiment(ur5, t_final=1.0, prior="oracle")


def test_default_run_converges_on_planar_2r(planar_2r: Robot) -> None:
    """All defaults, 1 kg payload: the 2R run is bounded and meets issue 12's numbers."""
    result = arm_experiment(planar_2r, t_final=10.0, payload=1.0).run(log_every=10)
    summary = result.summary
    assert not summary.partial
    assert summary.rms_after is not None
    assert np.max(summary.rms_after) <= 0.02
    assert summary.final_error_norm <= 0.01


def test_adaptation_box_holds_the_truth_after_heavy_payloads(example_robot: Robot) -> None:
    """The true base parameters after a payload of twice the arm's mass lie inside the box.

    The Lyapunov argument behind the projection needs the true parameters in the box; the
    payload term of the box's width is what keeps them there.
    """
    arm_mass = sum(inertia.mass for inertia in example_robot.model.inertias[1:])
    mass = 2.0 * float(arm_mass)
    ex = arm_experiment(
        example_robot,
        t_final=1.0,
        trajectory="sines",
        payload=PayloadOptions(mass=mass, com=(0.1, -0.1, 0.1)),
    )
    assert ex.payload is not None
    parameterization = ex.controller.parameterization
    before = parameterization.true_parameters(example_robot)
    after = parameterization.true_parameters(example_robot.with_payload(ex.payload.payload))
    assert np.linalg.norm(after - before) > 0.1 * mass  # the payload does change them
    for truth in (before, after):
        assert np.all(ex.controller.lower < truth)
        assert np.all(truth < ex.controller.upper)
    truth_logged = ex.plant.true_parameters(ex.payload.time, parameterization)
    np.testing.assert_allclose(truth_logged, after, rtol=0, atol=1e-12)


def test_payload_on_a_joint_axis_warns(planar_2r: Robot) -> None:
    """A point mass at link1's origin (on joint 1's axis) changes no base parameter: warning."""
    with pytest.warns(PayloadWarning, match="changes no base parameter") as record:
        ex = arm_experiment(planar_2r, t_final=1.0, payload=PayloadOptions(mass=1.0, link="link1"))
    assert len(record) == 1
    assert "link1" in str(record[0].message)
    assert record[0].filename == __file__  # stacklevel points at the caller
    parameterization = ex.controller.parameterization
    assert ex.payload is not None
    np.testing.assert_allclose(
        parameterization.true_parameters(planar_2r.with_payload(ex.payload.payload)),
        parameterization.true_parameters(planar_2r),
        atol=1e-12,
    )


def test_payload_off_the_axis_does_not_warn(planar_2r: Robot) -> None:
    """A payload that changes the base parameters (at the tip, or offset on link1) is silent."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", PayloadWarning)
        arm_experiment(planar_2r, t_final=1.0, payload=1.0)
        arm_experiment(
            planar_2r, t_final=1.0, payload=PayloadOptions(mass=1.0, link="link1", com=(0.2, 0, 0))
        )


def test_the_composite_law_forgets_nothing_where_the_positions_are_noisy(planar_2r: Robot) -> None:
    """Noisy positions turn the composite law's forgetting off, unless it is given; else as is."""
    noisy = LoopOptions(control_rate=1000.0, position_noise=1e-4, velocity_filter=50.0)
    encoder = LoopOptions(control_rate=1000.0, encoder_counts=4096, velocity_filter=50.0)
    composite = LawOptions(law="composite")
    assert law_for_loop(composite, noisy).options == {"forgetting": 0.0}
    assert law_for_loop(composite, encoder).options == {"forgetting": 0.0}
    assert law_for_loop(composite, LoopOptions(control_rate=1000.0)) == composite
    given = LawOptions(law="composite", options={"forgetting": 1.0})
    assert law_for_loop(given, noisy) == given
    assert law_for_loop(LawOptions(law="gradient"), noisy) == LawOptions(law="gradient")
    ex = arm_experiment(planar_2r, law=composite, loop=noisy, t_final=1.0, trajectory="sines")
    assert ex.controller.law.forgetting == 0.0
