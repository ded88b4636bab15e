"""The RK4 closed loop: input checks, logging, divergence, interruption and convergence order."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pinadapt import (
    DimensionError,
    DivergenceError,
    InvalidValueError,
    Robot,
    lesson,
)
from pinadapt.control.controller import SlotineLi
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.exceptions import SimulationInterrupted
from pinadapt.lesson.experiment import lesson_experiment
from pinadapt.lesson.parameterization import LessonParameterization
from pinadapt.lesson.plant import LessonPlant
from pinadapt.lesson.trajectory import LessonTrajectory
from pinadapt.simulation.experiment import Experiment
from pinadapt.simulation.loop import RunOptions, SimulationResult, simulate
from pinadapt.simulation.plant import PinocchioPlant

pytestmark = pytest.mark.slow  # whole closed-loop runs

LESSON_COLUMNS = [
    "t", "q1", "q2", "qd1", "qd2", "e1", "e2", "qdot1", "qdot2",
    "thetaHat1", "thetaHat2", "thetaHat3", "thetaHat4", "thetaHat5",
    "thetaTrue1", "thetaTrue2", "thetaTrue3", "thetaTrue4", "thetaTrue5",
    "tau1", "tau2",
]  # fmt: skip


def _unbounded_controller(K_D: object = lesson.K_D) -> SlotineLi:
    return SlotineLi(LessonParameterization(), Lambda=lesson.LAMBDA, K_D=K_D, Gamma=lesson.GAMMA)


#: The keywords of RunOptions (how a run is carried out).
RUN_FIELDS = ("log_every", "lyapunov", "progress", "backend", "status")


def _run(**kwargs: object) -> SimulationResult:
    """The lesson's plant (no payload) and trajectory with an unbounded controller."""
    options: dict[str, object] = {
        "theta_hat0": lesson.THETA_HAT_0,
        "t_final": 0.2,
        "dt": 1e-3,
        "q0": np.zeros(2),
    }
    options.update(kwargs)
    controller = options.pop("controller", _unbounded_controller())
    plant = options.pop("plant", LessonPlant(steps=()))
    run = {k: options.pop(k) for k in RUN_FIELDS if k in options}
    return simulate(
        plant,
        controller,
        LessonTrajectory(),
        **options,
        options=RunOptions(**run),  # type: ignore[arg-type]
    )


def _run_experiment(
    ex: Experiment, *, backend: str = "python", **kwargs: object
) -> SimulationResult:
    """Simulate ``ex`` (as ``Experiment.run``) with the given backend."""
    return simulate(
        ex.plant,
        ex.controller,
        ex.trajectory,
        theta_hat0=ex.theta_hat0,
        t_final=ex.t_final,
        dt=ex.dt,
        q0=ex.q0,
        options=RunOptions(backend=backend, **kwargs),  # type: ignore[arg-type]
    )


@pytest.fixture(scope="module")
def short_lesson() -> SimulationResult:
    """The lesson's experiment (payload at 3 s) over its first 4 s, every step logged."""
    return lesson_experiment(t_final=4.0).run()


@pytest.fixture(scope="module", params=["compiled", "python"])
def backend(request: pytest.FixtureRequest) -> str:
    """Both backends of simulate on the lesson's loop (compiled: skipped without casadi)."""
    if request.param == "compiled":
        pytest.importorskip("casadi")
    return str(request.param)


@pytest.mark.parametrize(
    ("options", "name"),
    [
        ({"dt": 0.0}, "dt"),
        ({"dt": -1e-3}, "dt"),
        ({"dt": math.nan}, "dt"),
        ({"t_final": math.nan}, "t_final"),
        ({"t_final": -1.0}, "t_final"),
        ({"t_final": math.inf}, "t_final"),
        ({"log_every": 0}, "log_every"),
        ({"log_every": -3}, "log_every"),
        ({"log_every": 2.5}, "log_every"),
        ({"theta_hat0": [1.0, 2.0, np.nan, 4.0, 5.0]}, "theta_hat0"),
        ({"q0": [0.0, np.inf]}, "q0"),
    ],
)
def test_invalid_inputs(options: dict[str, object], name: str) -> None:
    """Non-positive or non-finite steps, durations, decimations and states are rejected."""
    with pytest.raises(InvalidValueError) as info:
        _run(**options)
    assert info.value.name == name


def test_mismatched_sizes(kinova: Robot) -> None:
    """A plant, controller or initial state of the wrong size raises DimensionError."""
    with pytest.raises(DimensionError):
        _run(plant=PinocchioPlant(kinova))
    with pytest.raises(DimensionError):
        _run(theta_hat0=np.ones(4))
    with pytest.raises(DimensionError):
        _run(q0=np.zeros(3))


def test_log_every_decimates_and_keeps_the_last_row(backend: str) -> None:
    """log_every k logs every k-th step plus the last, with the same values as a full log."""
    ex = dataclasses.replace(
        lesson_experiment(t_final=1.0), plant=LessonPlant(steps=((0.5, lesson.THETA_STEP),))
    )
    full = _run_experiment(ex, backend=backend)
    assert full.summary.rms_after is not None
    steps = 1000
    for k in (1, 7, 100, 1000, 1500):
        result = _run_experiment(ex, backend=backend, log_every=k)
        expected = list(range(0, steps + 1, k))
        if expected[-1] != steps:
            expected.append(steps)
        assert result.t.size == len(expected) <= math.ceil(steps / k) + 1
        assert result.t[-1] == pytest.approx(1.0, abs=1e-12)
        names, rows = result.table()
        full_names, full_rows = full.table()
        assert names == full_names
        np.testing.assert_array_equal(rows, full_rows[expected])
        # Summary statistics use every step, not the logged ones.
        np.testing.assert_array_equal(result.summary.rms_before, full.summary.rms_before)
        np.testing.assert_array_equal(result.summary.rms_after, full.summary.rms_after)
        np.testing.assert_array_equal(result.summary.peak_tau, full.summary.peak_tau)
        assert result.summary.steps == steps


def test_result_columns_and_summary(short_lesson: SimulationResult) -> None:
    """Columns follow the lesson's names then V; the summary is JSON-ready and consistent."""
    names, rows = short_lesson.table()
    assert names == [*LESSON_COLUMNS, "V"]
    assert short_lesson.table(lyapunov=False)[0] == LESSON_COLUMNS
    assert rows.shape == (4001, 22)
    s = short_lesson.summary
    assert s.payload_time == 3.0
    assert s.t_final == pytest.approx(4.0)
    assert s.dt == 1e-3
    assert s.steps == 4000
    assert not s.partial
    assert s.reason is None
    before = short_lesson.t < 3.0
    np.testing.assert_allclose(
        s.rms_before, np.sqrt(np.mean(short_lesson.e[before] ** 2, axis=0)), rtol=1e-12
    )
    np.testing.assert_allclose(
        s.rms_after, np.sqrt(np.mean(short_lesson.e[~before] ** 2, axis=0)), rtol=1e-12
    )
    np.testing.assert_array_equal(s.theta_hat_final, short_lesson.theta_hat[-1])
    np.testing.assert_array_equal(s.theta_true_final, lesson.THETA_NOMINAL + lesson.THETA_STEP)
    np.testing.assert_allclose(s.peak_tau, np.max(np.abs(short_lesson.tau), axis=0))
    assert s.final_error_norm == pytest.approx(np.linalg.norm(short_lesson.e[-1]))
    assert s.lyapunov_max_rise is not None
    assert s.lyapunov_max_rise <= 1e-9
    assert short_lesson.event_times == (3.0,)
    assert short_lesson.parameter_names == lesson.PARAMETER_NAMES
    json.dumps(s.as_dict())
    # The true parameters step at exactly 3 s in the log.
    np.testing.assert_array_equal(short_lesson.theta_true[2999], lesson.THETA_NOMINAL)
    np.testing.assert_array_equal(
        short_lesson.theta_true[3000], lesson.THETA_NOMINAL + lesson.THETA_STEP
    )


def test_defaults_and_options(planar_2r: Robot) -> None:
    """Defaults: q0 on the trajectory, θ̂(0) clipped, NaN V without lyapunov, no rms_after."""
    controller = SlotineLi(
        BaseParameterization(planar_2r),
        Lambda=5.0,
        K_D=[20.0, 15.0],
        Gamma=0.1,
        lower=-1.0,
        upper=2.0,
    )
    theta0 = np.array([-5.0, 0.0, 5.0, 0.5, 0.5, 0.5])
    result = simulate(
        PinocchioPlant(planar_2r),
        controller,
        LessonTrajectory(),
        theta_hat0=theta0,
        t_final=0.05,
        dt=1e-3,
        options=RunOptions(lyapunov=False),
    )
    np.testing.assert_allclose(result.q[0], LessonTrajectory()(0.0).q, atol=1e-15)
    np.testing.assert_array_equal(result.e[0], np.zeros(2))
    np.testing.assert_array_equal(result.theta_hat[0], [-1.0, 0.0, 2.0, 0.5, 0.5, 0.5])
    assert np.all(np.isnan(result.lyapunov))
    assert result.summary.lyapunov_max_rise is None
    assert result.summary.rms_after is None
    assert result.summary.payload_time is None
    assert np.all(np.isfinite(result.theta_true))  # the base parameters of the URDF arm
    assert result.q_final.shape == (planar_2r.nq,)


def test_zero_duration_logs_one_row() -> None:
    """t_final = 0 logs the initial state only."""
    result = _run(t_final=0.0)
    assert result.t.tolist() == [0.0]
    np.testing.assert_array_equal(result.theta_hat[0], lesson.THETA_HAT_0)
    np.testing.assert_allclose(result.tau[0], [29.575, 42.5375], atol=1e-12)


@pytest.mark.parametrize("K_D", [1e6, 60.0])
def test_divergence_raises_with_partial_result(K_D: float, backend: str) -> None:
    """Gains far too stiff for dt raise DivergenceError with its time and the log so far."""
    with pytest.raises(DivergenceError) as info:
        _run(controller=_unbounded_controller(K_D), dt=0.01, t_final=8.0, backend=backend)
    error = info.value
    assert 0.0 < error.time < 1.0
    assert error.quantity in {"tau", "q", "qdot", "theta_hat"}
    assert f"{error.time:.6g}" in str(error)
    partial = error.partial
    assert isinstance(partial, SimulationResult)
    assert partial.t.size >= 1
    assert partial.t[-1] <= error.time
    assert partial.summary.partial
    assert partial.summary.reason == "diverged"
    for array in (partial.q, partial.qdot, partial.tau, partial.theta_hat):
        assert np.all(np.isfinite(array))


def test_keyboard_interrupt_gives_partial_result(backend: str) -> None:
    """A KeyboardInterrupt from the progress callback gives SimulationInterrupted with a log."""
    calls: list[tuple[int, int]] = []

    def progress(step: int, steps: int) -> None:
        calls.append((step, steps))
        if step >= 500:
            raise KeyboardInterrupt

    t_final = 1.0 if backend == "python" else 6.0  # the compiled loop reports per chunk
    with pytest.raises(SimulationInterrupted) as info:
        _run_experiment(lesson_experiment(t_final=t_final), backend=backend, progress=progress)
    error = info.value
    partial = error.partial
    assert isinstance(partial, SimulationResult)
    first = calls[-1][0]  # the step at which the interrupt came
    assert first >= 500
    assert partial.t.size == first + (1 if backend == "python" else 0)
    assert error.time == pytest.approx(partial.t[-1])
    assert partial.summary.partial
    assert partial.summary.reason == "interrupted"
    assert all(steps == round(t_final * 1000) for _, steps in calls)


def test_progress_is_reported_to_the_end(backend: str) -> None:
    """The progress callback runs about 200 times, increasing, ending with (steps, steps)."""
    calls: list[tuple[int, int]] = []
    _run(t_final=2.0, backend=backend, progress=lambda step, steps: calls.append((step, steps)))
    assert calls[-1] == (2000, 2000)
    assert 150 <= len(calls) <= 250 if backend == "python" else len(calls) >= 1
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)


@pytest.mark.parametrize("steps", [150, 300, 1000])
def test_python_loop_reports_progress_every_steps_over_200(steps: int) -> None:
    """The Python loop calls progress at every max(1, steps // 200)-th step, then at the end."""
    calls: list[tuple[int, int]] = []
    _run(t_final=steps * 1e-3, lyapunov=False, progress=lambda k, n: calls.append((k, n)))
    every = max(1, steps // 200)
    assert calls == [(k, steps) for k in range(0, steps, every)] + [(steps, steps)]


def test_default_start_is_the_desired_configuration() -> None:
    """Without q0 the run starts at q_d(0), from the plant's neutral (a plant with no robot)."""
    result = _run(q0=None, t_final=0.0)
    np.testing.assert_allclose(result.q[0], LessonTrajectory()(0.0).q, atol=1e-15)


def test_rk4_is_fourth_order(backend: str) -> None:
    """Halving dt divides the closed loop's error at t = 1 s by about 16."""

    def final_state(dt: float) -> np.ndarray:
        result = _run(
            t_final=1.0, dt=dt, lyapunov=False, log_every=round(1.0 / dt), backend=backend
        )
        return np.concatenate([result.q[-1], result.qdot[-1], result.theta_hat[-1]])

    reference = final_state(4e-3 / 16)
    errors = [np.linalg.norm(final_state(dt) - reference) for dt in (4e-3, 2e-3, 1e-3)]
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(10.0 < ratio < 22.0 for ratio in ratios), (errors, ratios)


def test_full_gains_run() -> None:
    """A non-diagonal gain runs with the same law (V does not rise)."""
    full = SlotineLi(
        LessonParameterization(), Lambda=[[5.0, 0.5], [0.5, 5.0]], K_D=lesson.K_D,
        Gamma=lesson.GAMMA,
    )  # fmt: skip
    result = _run(controller=full, t_final=1.0)
    assert np.max(np.diff(result.lyapunov)) <= 1e-9


def test_one_hour_run_keeps_the_log_bounded() -> None:
    """A 1-hour simulated run completes with a decimated log whose size does not grow per step.

    The compiled loop where it is available (hours are what it is for; the Python loop's
    decimation is tested above on shorter runs), else the Python loop (about 2 minutes).
    """
    from pinadapt.lesson.experiment import lesson_experiment

    result = lesson_experiment(t_final=3600.0, dt=0.02).run(
        log_every=500, lyapunov=False, backend="auto"
    )
    assert result.summary.partial is False
    assert result.summary.steps == 180_000
    assert result.t.shape == (361,)
    assert result.t[-1] == pytest.approx(3600.0)
    total = sum(a.nbytes for a in (result.q, result.theta_hat, result.tau, result.theta_true))
    assert total < 100_000
    assert np.all(np.isfinite(result.summary.rms_after))


def test_lyapunov_recomputed_from_the_log(planar_2r: Robot) -> None:
    """The logged V equals ½ sᵀ M s + ½ θ̃ᵀ Γ⁻¹ θ̃ rebuilt from the logged e, q̇, θ̂ and θ_true.

    s = q̇ − q̇_d + Λ e with the desired motion evaluated at the logged times, M from
    Pinocchio's crba on the true arm (payload included after its time), Γ⁻¹ by numpy; on the
    generic loop (physical arm, payload at 0.2 s) and on the lesson's kernel (θ-space plant).
    """
    from pinadapt.model.payload import PayloadEvent, point_mass

    event = PayloadEvent(0.2, point_mass(2.0, "tip", [0.1, 0.05, 0.0]))
    rng = np.random.default_rng(3)
    parameterization = BaseParameterization(planar_2r)
    truth = parameterization.true_parameters(planar_2r)
    Gamma = np.diag(rng.uniform(0.5, 2.0, truth.size))
    physical = SlotineLi(parameterization, Lambda=[4.0, 6.0], K_D=[20.0, 15.0], Gamma=Gamma)
    trajectory = LessonTrajectory()
    result = simulate(
        PinocchioPlant(planar_2r, [event]),
        physical,
        trajectory,
        theta_hat0=0.7 * truth,
        t_final=0.4,
        dt=1e-3,
        options=RunOptions(log_every=7),
    )
    loaded = planar_2r.with_payload(event.payload).model
    models = [loaded if t >= event.time else planar_2r.model for t in result.t]
    _check_logged_lyapunov(result, physical, trajectory, models)
    assert np.ptp(result.theta_true, axis=0).max() > 0.1  # θ_true does change at the payload

    ex = lesson_experiment(t_final=4.0)
    kernel = _run_experiment(ex, log_every=50)
    _check_logged_lyapunov(kernel, ex.controller, ex.trajectory, None)


def _check_logged_lyapunov(
    result: SimulationResult, controller: SlotineLi, trajectory: object, models: object
) -> None:
    Lambda, Gamma_inv = controller.Lambda, np.linalg.inv(controller.Gamma)
    for i, t in enumerate(result.t):
        desired = trajectory(float(t))  # type: ignore[operator]
        np.testing.assert_allclose(result.q_d[i], desired.q, rtol=0, atol=1e-12)
        s = result.qdot[i] - desired.qdot + Lambda @ result.e[i]
        if models is None:  # the lesson's θ-space plant
            M = lesson.mass_matrix(result.q[i], result.theta_true[i])
        else:
            model = models[i]  # type: ignore[index]
            M = np.array(pin.crba(model, model.createData(), result.q[i]))
            M = np.triu(M) + np.triu(M, 1).T
        tilde = result.theta_hat[i] - result.theta_true[i]
        expected = 0.5 * s @ M @ s + 0.5 * tilde @ Gamma_inv @ tilde
        assert result.lyapunov[i] == pytest.approx(expected, rel=1e-10, abs=1e-12)


class _FailingPlant(LessonPlant):
    """The lesson's plant whose joint-2 acceleration becomes ``value`` from t = 0.05 s on."""

    def __init__(self, value: float) -> None:
        super().__init__(steps=())
        self.value = value

    def acceleration(self, t, q, qdot, tau):  # type: ignore[no-untyped-def]
        """The lesson's acceleration, broken on joint 2 late in the run."""
        accel = np.array(super().acceleration(t, q, qdot, tau), dtype=float)
        if t >= 0.05:
            accel[1] = self.value
        return accel


def test_divergence_names_the_part_and_components_that_blew_up() -> None:
    """A NaN acceleration of joint 2 is reported as q̇'s component 1; a huge one as 'exploded'."""
    # RK4's last stage of the step to 0.05 s sees the broken acceleration first: q̇ changes
    # by dt/6 times it in that step, q not yet.
    with pytest.raises(DivergenceError) as info:
        _run(plant=_FailingPlant(math.nan), backend="python")
    assert info.value.quantity == "qdot"
    assert "qdot is not finite (components [1])" in str(info.value)
    assert info.value.time == pytest.approx(0.05)
    with pytest.raises(DivergenceError) as info:
        _run(plant=_FailingPlant(1.2e14), backend="python")
    assert info.value.quantity == "qdot"  # 1.2e14 · dt / 6 = 2e10 rad/s
    assert "qdot exploded (max |value| 2e+10)" in str(info.value)


@pytest.mark.parametrize(
    ("part", "expected"),
    [(0, "q"), (2, "qdot"), (4, "theta_hat"), (None, "state")],
)
def test_blown_picks_the_first_part_at_the_limit(part: int | None, expected: str) -> None:
    """Blown blames q, q̇ or θ̂ (whichever first reaches |·| = DIVERGENCE_LIMIT), else 'state'."""
    from pinadapt.simulation.records import DIVERGENCE_LIMIT, blown

    x = np.full(6, 1e5)  # q (2), qdot (2), theta_hat (2): each well below the limit
    if part is not None:
        x[part], x[part + 1] = DIVERGENCE_LIMIT, 0.0  # |part| exactly at the limit: blown
    name, values = blown(x, 2, 2)
    assert name == expected
    slices = {"q": x[:2], "qdot": x[2:4], "theta_hat": x[4:], "state": x}
    np.testing.assert_array_equal(values, slices[expected])


def test_status_lines_go_to_stderr(capsys: pytest.CaptureFixture[str]) -> None:
    """The default status callback prints 'pinadapt: <message>' on stderr, nothing on stdout."""
    from pinadapt.simulation.loop import print_status

    print_status("compiling")
    captured = capsys.readouterr()
    assert (captured.out, captured.err) == ("", "pinadapt: compiling\n")


def test_summary_as_dict_is_every_field_json_ready() -> None:
    """Summary.as_dict has every field with its value, arrays as lists; columns() ends with V."""
    result = _run(t_final=0.05)
    summary = result.summary
    assert summary.partial is False
    assert summary.saturated_fraction is None  # no torque limits
    as_dict = summary.as_dict()
    assert list(as_dict) == [f.name for f in dataclasses.fields(summary)]
    for name, value in as_dict.items():
        expected = getattr(summary, name)
        if isinstance(expected, np.ndarray):
            assert value == expected.tolist()
        else:
            assert value == expected or (value is None and expected is None)
    assert json.loads(json.dumps(as_dict)) == as_dict
    columns = result.columns()
    assert list(columns)[-1] == "V"
    np.testing.assert_array_equal(columns["V"], result.lyapunov)
    assert "V" not in result.columns(lyapunov=False)


def test_divergence_at_the_first_step_gives_an_empty_log() -> None:
    """A torque beyond the limit at t = 0 (q far off) leaves zero rows and an empty summary."""
    with pytest.raises(DivergenceError) as info:
        _run(q0=np.array([1e9, 0.0]), backend="python")
    partial = info.value.partial
    assert info.value.time == 0.0
    assert partial.t.size == 0
    assert partial.theta_hat.shape == (0, 5)
    summary = partial.summary
    assert math.isnan(summary.final_error_norm)
    assert summary.theta_hat_final.shape == (0,)
    assert summary.theta_true_final is None
    assert summary.t_final == 0.0
    assert summary.lyapunov_max_rise is None


class _UnknownTruthPlant(LessonPlant):
    """The lesson's plant that does not know the true parameters in the estimate's terms."""

    def true_parameters(self, t, parameterization):  # type: ignore[no-untyped-def]
        """Unknown: ``None``."""
        return None


def test_unknown_truth_is_nan_in_the_log_and_none_in_the_summary() -> None:
    """Without true parameters the log's θ and V are NaN and the summary has no θ or V rise."""
    result = _run(plant=_UnknownTruthPlant(steps=()), t_final=0.02)
    assert np.all(np.isnan(result.theta_true))
    assert np.all(np.isnan(result.lyapunov))
    assert result.summary.theta_true_final is None
    assert result.summary.lyapunov_max_rise is None
    np.testing.assert_array_equal(result.summary.theta_hat_final, result.theta_hat[-1])


def test_max_rise_skips_only_the_steps_that_reach_an_event() -> None:
    """V's largest rise: over any two rows; the step reaching an event and non-finite V excluded."""
    from pinadapt.simulation.result import max_rise

    assert max_rise(np.array([0.0, 0.1]), np.array([1.0, 1.5]), ()) == pytest.approx(0.5)
    assert max_rise(np.array([0.0]), np.array([1.0]), ()) is None
    t = np.array([0.0, 0.1, 0.2, 0.3])
    V = np.array([1.0, 0.9, 5.0, 4.8])  # the jump is the step that reaches the event at 0.2
    assert max_rise(t, V, (0.2,)) == pytest.approx(-0.1)
    assert max_rise(t, V, (0.15,)) == pytest.approx(-0.1)  # reached inside the step
    assert max_rise(t, V, ()) == pytest.approx(4.1)
    assert max_rise(t[:2], V[:2], (0.05,)) is None  # the only step reaches the event
    later = np.array([1.0, 0.9, 5.0, 5.3])  # the step after the event's row counts again
    assert max_rise(t, later, (0.2,)) == pytest.approx(0.3)
    two = np.array([1.0, 9.0, 20.0, 20.3])  # each event removes its own step
    assert max_rise(t, two, (0.05, 0.2)) == pytest.approx(0.3)
    assert max_rise(t, np.array([1.0, np.inf, 0.5, 0.4]), ()) is None


def test_a_compiler_that_fails_is_the_backends_reason(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """A compiler that exits with an error: auto runs Python and says why; compiled raises it."""
    pytest.importorskip("casadi")
    from pinadapt import BackendError

    cc = tmp_path / "cc"
    cc.write_text("#!/bin/sh\necho 'no space left on device' >&2\nexit 1\n")
    cc.chmod(0o755)
    monkeypatch.setenv("CC", str(cc))
    monkeypatch.setenv("PINADAPT_CACHE_DIR", str(tmp_path / "cache"))
    messages: list[str] = []
    result = _run(t_final=0.01, backend="auto", status=messages.append)
    assert any(message.startswith("compiling") for message in messages), messages
    assert result.summary.backend == "python"
    reason = result.summary.backend_reason or ""
    assert "no space left on device" in reason
    with pytest.raises(BackendError) as info:
        _run(t_final=0.01, backend="compiled", status=lambda message: None)
    assert str(info.value) == f"the compiled backend is not available: {reason}"


def test_sensors_need_a_control_rate_and_sizes_are_checked() -> None:
    """Inexact sensors without sampling, a q̇0 or trajectory of the wrong size: exact messages."""
    from pinadapt.simulation.sensors import Sensors

    with pytest.raises(InvalidValueError) as info:
        _run(sensors=Sensors(position_noise=1e-3))
    assert str(info.value) == "'sensors' need a control rate (sampling=Sampling(rate))"
    with pytest.raises(DimensionError) as info:
        _run(qdot0=np.zeros(3))
    assert str(info.value) == "'qdot0' must have shape (2,), got (3,)"


def test_joint_counts_must_agree() -> None:
    """A trajectory for another number of joints is refused, naming all three counts."""
    from pinadapt import SumOfSines

    three = SumOfSines.exciting(np.zeros(3), np.full(3, 0.1), base_frequency=1.0, seed=0)
    with pytest.raises(DimensionError) as info:
        simulate(
            LessonPlant(steps=()), _unbounded_controller(), three,
            theta_hat0=lesson.THETA_HAT_0, t_final=0.01, dt=1e-3,
        )  # fmt: skip
    assert (
        str(info.value) == "'plant/controller/trajectory joints' must have shape (2,), got (2, 3)"
    )


def test_long_runs_fill_the_log_to_max_log_rows_at_most() -> None:
    """199 998 steps are logged every 2nd step: 100 000 rows, exactly MAX_LOG_ROWS."""
    pytest.importorskip("casadi")
    from pinadapt.simulation.loop import MAX_LOG_ROWS

    steps = 2 * (MAX_LOG_ROWS - 1)
    result = _run(t_final=steps * 1e-3, backend="compiled", lyapunov=False)
    assert result.t.size == MAX_LOG_ROWS
    assert result.t[1] == pytest.approx(2e-3)
    assert result.summary.steps == steps
    assert result.summary.backend == "compiled"


def test_backend_defaults_to_auto(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without backend= and PINADAPT_BACKEND the loop is "auto"; an unknown name is refused."""
    from pinadapt import UnknownNameError

    monkeypatch.delenv("PINADAPT_BACKEND", raising=False)
    result = _run(t_final=0.01, status=lambda message: None)
    assert result.summary.backend in ("compiled", "python")
    monkeypatch.setenv("PINADAPT_BACKEND", "fastest")
    with pytest.raises(UnknownNameError, match="fastest"):
        _run(t_final=0.01)


def test_saturated_fraction_is_the_share_of_logged_steps_at_a_limit() -> None:
    """With torque limits the summary's saturated share equals the one recomputed from the log."""
    free = _run(t_final=0.3, backend="python")
    limits = 0.9 * np.abs(free.tau).max(axis=0)  # reached near the peaks only
    controller = SlotineLi(
        LessonParameterization(), Lambda=lesson.LAMBDA, K_D=lesson.K_D, Gamma=lesson.GAMMA,
        torque_limits=limits,
    )  # fmt: skip
    result = _run(controller=controller, t_final=0.3, backend="python")
    at_limit = np.any(np.abs(result.tau) >= limits, axis=1)  # every step is logged
    assert 0.0 < at_limit.mean() < 1.0
    assert result.summary.saturated_fraction == pytest.approx(at_limit.mean(), abs=1e-15)
