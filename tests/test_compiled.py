"""The compiled backend: the Python loop's numbers for every law and loop, fallbacks, caches."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pinadapt import BackendError, Robot, arm_experiment, lesson
from pinadapt.control.adaptation.options import LawOptions
from pinadapt.lesson.experiment import lesson_experiment, physical_lesson_experiment
from pinadapt.lesson.trajectory import LessonTrajectory
from pinadapt.scenario import experiment_options
from pinadapt.simulation.experiment import Experiment
from pinadapt.simulation.loop import SimulationResult
from pinadapt.simulation.options import LoopOptions, PayloadOptions
from pinadapt.simulation.plant import PinocchioPlant

pytestmark = pytest.mark.slow  # compiles C libraries, runs every loop compiled and in Python

pytest.importorskip("casadi")

FIELDS = ("t", "q", "q_d", "e", "qdot", "theta_hat", "theta_true", "tau", "lyapunov")


def _both(ex: Experiment, **kwargs: object) -> tuple[SimulationResult, SimulationResult]:
    compiled = ex.run(backend="compiled", **kwargs)  # type: ignore[arg-type]
    python = ex.run(backend="python", **kwargs)  # type: ignore[arg-type]
    assert compiled.summary.backend == "compiled"
    assert python.summary.backend == "python"
    return compiled, python


def _same(x: Any, y: Any, rtol: float, name: str) -> None:
    """Arrays equal to ``rtol`` relative to ``y``'s largest magnitude, NaN where ``y`` is."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    assert x.shape == y.shape, name
    np.testing.assert_array_equal(np.isfinite(x), np.isfinite(y), err_msg=name)
    finite = np.isfinite(y)
    scale = max(1e-300, float(np.max(np.abs(y[finite])))) if finite.any() else 1.0
    assert np.max(np.abs(x[finite] - y[finite]), initial=0.0) <= rtol * scale, name


def _assert_same_run(a: SimulationResult, b: SimulationResult, rtol: float = 1e-10) -> None:
    """Every logged column, the final state and the summary agree to ``rtol`` (relative)."""
    for name in FIELDS:
        _same(getattr(a, name), getattr(b, name), rtol, name)
    for name in ("q_measured", "qdot_measured"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if y is not None:
            _same(x, y, rtol, name)
    np.testing.assert_allclose(a.q_final, b.q_final, rtol=rtol, atol=rtol)
    s, t = a.summary, b.summary
    for name in ("rms_before", "peak_tau", "theta_hat_final"):
        np.testing.assert_allclose(getattr(s, name), getattr(t, name), rtol=rtol)
    for name in ("rms_after", "torque_noise_rms", "saturated_fraction"):
        x, y = getattr(s, name), getattr(t, name)
        assert (x is None) == (y is None), name
        if y is not None:
            np.testing.assert_allclose(x, y, rtol=rtol, atol=1e-300)
    assert (s.steps, s.t_final, s.payload_time) == (t.steps, t.t_final, t.payload_time)
    assert s.control_period == t.control_period
    if t.lyapunov_max_rise is None:
        assert s.lyapunov_max_rise is None
    else:
        assert s.lyapunov_max_rise == pytest.approx(t.lyapunov_max_rise, rel=1e-6, abs=1e-12)


def _arm(robot: Robot, t_final: float = 0.3, **options: Any) -> Experiment:
    """``arm_experiment`` with a payload halfway (short, to bound compile and test time)."""
    payload = PayloadOptions(mass=1.0, time=0.5 * t_final, com=(0.05, 0.0, 0.02))
    return arm_experiment(robot, t_final=t_final, payload=payload, **options)


#: The loops of the scenario matrix (and the sampled loop's other options).
LOOPS = {
    "ideal": LoopOptions(),
    "zoh": LoopOptions(control_rate=1000.0),
    "noise_filter": LoopOptions(control_rate=1000.0, position_noise=1e-4, velocity_filter=50.0),
    "limits": LoopOptions(
        control_rate=1000.0, position_noise=1e-4, velocity_filter=50.0, torque_limits="urdf"
    ),
    "friction": LoopOptions(friction=(0.5, 0.3)),
    "adapt_friction": LoopOptions(friction=(0.5, 0.3), adapt_friction=True),
    "rk4_delay_encoder": LoopOptions(
        control_rate=500.0,
        discrete_update="rk4",
        delay=True,
        encoder_counts=4096,
        velocity_filter=30.0,
        velocity_filter_order=1,
    ),
    "saturation_aware": LoopOptions(torque_limits=2.0, saturation_aware=True),
    "saturation_aware_sampled": LoopOptions(
        control_rate=1000.0, torque_limits=2.0, saturation_aware=True
    ),
    "desired_acceleration": LoopOptions(adaptation_acceleration="desired"),
    "desired_acceleration_aware": LoopOptions(
        control_rate=1000.0,
        torque_limits=2.0,
        saturation_aware=True,
        adaptation_acceleration="desired",
    ),
}
#: The laws of the scenario matrix (and the robust modifications).
LAWS = {
    "gradient": LawOptions(),
    "composite": LawOptions(law="composite"),
    "bregman_payload": LawOptions(law="bregman", adapt="payload"),
    "none": LawOptions(law="none"),
    "leakage_dead_zone": LawOptions(leakage=0.1, dead_zone=0.01),
    "composite_leakage": LawOptions(law="composite", leakage=0.05),
}
#: Law x loop cells run on the 2R (every law in the ideal loop, every loop option with the
#: gradient law, the stateful laws in the sampled options).
CELLS = [(law, "ideal") for law in LAWS] + [("gradient", loop) for loop in LOOPS if loop != "ideal"]
CELLS += [("composite", loop) for loop in ("limits", "adapt_friction", "rk4_delay_encoder")]
CELLS += [("composite", "saturation_aware"), ("composite_leakage", "rk4_delay_encoder")]
CELLS += [("bregman_payload", loop) for loop in ("limits", "rk4_delay_encoder", "friction")]
CELLS += [("leakage_dead_zone", "rk4_delay_encoder"), ("none", "saturation_aware_sampled")]
CELLS += [("composite", "desired_acceleration"), ("composite", "desired_acceleration_aware")]


@pytest.mark.parametrize(("law", "loop"), CELLS, ids=[f"{a}-{b}" for a, b in CELLS])
def test_every_law_and_loop_equals_the_python_loop(planar_2r: Robot, law: str, loop: str) -> None:
    """A law in a loop on the 2R with a payload halfway: every logged column to 1e-10."""
    ex = _arm(planar_2r, 0.3, law=LAWS[law], loop=LOOPS[loop], trajectory="sines")
    _assert_same_run(*_both(ex))


def test_bregman_standard_equals_the_python_loop_to_its_conditioning(planar_2r: Robot) -> None:
    """Bregman on the 2R's 20 standard parameters: the runs agree to the metric's round-off.

    The metric (1/γ) H + Γ⁻¹ has a condition number of about 9e8 here, so its two solves (the
    engine's Cholesky, NumPy's LU) agree to about cond · eps ≈ 1e-9, not 1e-10.
    """
    ex = _arm(planar_2r, 0.3, law=LawOptions(law="bregman", adapt="standard"), trajectory="sines")
    _assert_same_run(*_both(ex), rtol=1e-8)


def test_lesson_replay_equals_the_python_loop() -> None:
    """The lesson's θ-space loop, through its θ step at 3 s, equals the Python loop's run."""
    _assert_same_run(*_both(lesson_experiment(t_final=3.5)))


def test_physical_2r_composite_replay() -> None:
    """`replay --physical --law composite` (the lesson's box and gains): the Python run."""
    _assert_same_run(*_both(physical_lesson_experiment(t_final=1.0, law="composite")))


@pytest.mark.parametrize("name", ["panda", "ur5", "kinova"])
def test_arms_equal_the_python_loop(name: str, request: pytest.FixtureRequest) -> None:
    """Panda, UR5 and kinova (continuous joints) with a payload: same run to 1e-10."""
    robot = request.getfixturevalue(name)
    compiled, python = _both(_arm(robot))
    assert compiled.summary.rms_after is not None
    _assert_same_run(compiled, python)


def test_continuous_joints_sampled_with_noise_and_filter(kinova: Robot) -> None:
    """Kinova's continuous joints measured with noise, on their circle, filtered: same run."""
    ex = _arm(kinova, 0.2, loop=LOOPS["noise_filter"], trajectory="sines")
    _assert_same_run(*_both(ex))


def test_the_sensor_noise_is_drawn_bit_for_bit(planar_2r: Robot) -> None:
    """The compiled loop's readings are the Python loop's exactly (the same generator's draws)."""
    loop = LoopOptions(control_rate=500.0, position_noise=1e-3, velocity_filter=50.0)
    ex = _arm(planar_2r, 0.1, loop=loop, trajectory="sines")
    compiled, python = _both(ex)
    np.testing.assert_array_equal(compiled.q_measured[:2], python.q_measured[:2])


def test_armature_damping_and_known_armature_torque(arm3: Robot) -> None:
    """An MJCF arm: plant armature and damping, the model's armature as known torque: same run."""
    payload = PayloadOptions(mass=0.5, time=0.15, link="tool")
    ex = arm_experiment(arm3, t_final=0.3, trajectory="sines", payload=payload)
    damped = PinocchioPlant(arm3, ex.plant.events)  # the file's damping (the model's plant: none)
    ex = dataclasses.replace(ex, plant=damped)
    assert np.any(ex.plant.damping)
    assert ex.controller._known is not None  # the model's armature, compiled too
    _assert_same_run(*_both(ex))


def test_decimated_log_and_no_lyapunov() -> None:
    """log_every and lyapunov=False give the Python loop's rows too."""
    _assert_same_run(*_both(physical_lesson_experiment(t_final=0.5), log_every=7, lyapunov=False))


def test_auto_says_which_ran(monkeypatch: pytest.MonkeyPatch) -> None:
    """Backend "auto" runs compiled where it can, and the result says so."""
    monkeypatch.setenv("PINADAPT_BACKEND", "auto")
    result = lesson_experiment(t_final=0.1).run()
    assert result.summary.backend == "compiled"
    assert result.summary.backend_reason is None


_NO_COMPILER = """
from pinadapt.lesson.experiment import lesson_experiment
summary = lesson_experiment(t_final=0.05).run().summary
print(summary.backend, "|", summary.backend_reason)
"""


def test_no_compiler_on_path_falls_back_with_its_reason(tmp_path: Path) -> None:
    """With no `cc` on PATH (and no CC), the default backend runs Python and says why."""
    env = {k: v for k, v in os.environ.items() if k not in ("CC", "PINADAPT_BACKEND")}
    env["PATH"] = str(tmp_path)  # an empty folder: no compiler anywhere
    done = subprocess.run(
        [sys.executable, "-c", _NO_COMPILER], env=env, capture_output=True, text=True, check=True
    )
    backend, reason = (part.strip() for part in done.stdout.split("|"))
    assert backend == "python"
    assert reason == "no C compiler: 'cc' was not found (install gcc, or set CC)"


def test_missing_compiler_falls_back(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """A CC that does not exist: auto runs Python and names it; compiled raises BackendError."""
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    ex = lesson_experiment(t_final=0.05)
    result = ex.run(backend="auto")
    assert result.summary.backend == "python"
    assert "no-such-cc" in (result.summary.backend_reason or "")
    with pytest.raises(BackendError, match="no C compiler"):
        ex.run(backend="compiled")


def test_missing_casadi_falls_back(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without casadi auto runs Python and names it; compiled raises BackendError."""
    monkeypatch.setitem(sys.modules, "casadi", None)  # import casadi now fails
    ex = lesson_experiment(t_final=0.05)
    result = ex.run(backend="auto")
    assert result.summary.backend == "python"
    assert "casadi" in (result.summary.backend_reason or "")
    with pytest.raises(BackendError, match="casadi"):
        ex.run(backend="compiled")


class _ShiftedTrajectory(LessonTrajectory):
    """The lesson's trajectory moved by 0.1 rad: a numeric override without a compiled form."""

    def __call__(self, t: float):  # type: ignore[no-untyped-def]
        point = super().__call__(t)
        return point._replace(q=point.q + 0.1)


def test_override_without_compiled_form_falls_back() -> None:
    """A subclass that changes the numbers but not symbolic() is never compiled."""
    ex = dataclasses.replace(lesson_experiment(t_final=0.05), trajectory=_ShiftedTrajectory())
    result = ex.run(backend="auto")
    assert result.summary.backend == "python"
    assert "overrides __call__" in (result.summary.backend_reason or "")


def test_what_is_not_compiled_falls_back_with_its_reason(planar_2r: Robot) -> None:
    """The composite law on the armature parameterisation (a central difference) runs Python."""
    from pinadapt import ArmatureParameterization, BaseParameterization
    from pinadapt.control.adaptation import Composite
    from pinadapt.control.controller import SlotineLi

    ex = _arm(planar_2r, 0.02, trajectory="sines")
    param = ArmatureParameterization(BaseParameterization(planar_2r))
    p = len(param.names)
    controller = SlotineLi(param, Lambda=10.0, K_D=5.0, law=Composite(np.eye(p)))
    ex = dataclasses.replace(ex, controller=controller, theta_hat0=np.zeros(p))
    result = ex.run(backend="auto")
    assert result.summary.backend == "python"
    assert "central difference" in (result.summary.backend_reason or "")
    with pytest.raises(BackendError, match="central difference"):
        ex.run(backend="compiled")


def test_unknown_backend_is_refused() -> None:
    """A misspelt backend lists the valid ones."""
    with pytest.raises(Exception, match="compiled"):
        lesson_experiment(t_final=0.05).run(backend="compield")


def test_gains_laws_and_bounds_compile_nothing(
    planar_2r: Robot, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """Other laws, modifications and bounds reuse the compiled parts.

    Only a new structure compiles: a full Λ (the stage applies it) and the composite law's
    momentum regressors, once each.
    """
    from pinadapt.control.controller import SlotineLi

    monkeypatch.setenv("PINADAPT_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr("pinadapt.codegen.cache._LOADED", {})
    ex = _arm(planar_2r, 0.05, trajectory="sines")
    assert ex.run(backend="compiled", status=lambda m: None).summary.compile_time_s is not None
    files = sorted((tmp_path / "cache").glob("*.so"))
    old = ex.controller
    variants = [
        SlotineLi(old.parameterization, Lambda=[[5.0, 0.5], [0.5, 5.0]], K_D=old.K_D, law=old.law),
        SlotineLi(old.parameterization, Lambda=old.Lambda, K_D=old.K_D, law=old.law),  # no box
    ]
    for options in (LawOptions(law="composite"), LawOptions(law="none", leakage=0.1)):
        variants.append(_arm(planar_2r, 0.05, trajectory="sines", law=options).controller)
    for controller in variants:
        run = dataclasses.replace(ex, controller=controller)
        compiled, python = _both(run)
        _assert_same_run(compiled, python)
    kinds = sorted(path.name.split("-")[0] for path in (tmp_path / "cache").glob("*.so"))
    assert len(kinds) == len(files) + 2, (kinds, [f.name for f in files])
    assert kinds.count("stage") == 2
    assert kinds.count("momentum") == 1


_CHILD = """
from pinadapt.lesson.experiment import lesson_experiment

ex = lesson_experiment(t_final=0.2)
result = ex.run(backend="compiled", status=lambda m: None)
print(result.summary.backend, repr(float(result.tau[-1, 0])))
"""


def test_two_processes_compile_at_once(tmp_path: Path) -> None:
    """Two processes compiling the same loop into an empty cache both succeed, same numbers."""
    env = {**os.environ, "PINADAPT_CACHE_DIR": str(tmp_path / "cache")}
    children = [
        subprocess.Popen(
            [sys.executable, "-c", _CHILD],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(2)
    ]
    outputs = [child.communicate(timeout=300) for child in children]
    assert all(child.returncode == 0 for child in children), outputs
    assert outputs[0][0] == outputs[1][0]
    assert outputs[0][0].startswith("compiled ")
    files = sorted(p.name for p in (tmp_path / "cache").iterdir())
    assert all(name.endswith(".so") for name in files), files
    assert [name.split("-")[0] for name in files] == ["loop", "plant", "stage", "trajectory"]


def test_cli_says_which_backend_ran(tmp_path: Path) -> None:
    """`replay --physical --backend compiled` runs compiled and says so on stderr, once."""
    import contextlib
    import io

    from pinadapt.cli.main import main

    stdout, stderr = io.StringIO(), io.StringIO()
    argv = ["replay", "--physical", "--t-final", "0.2", "--out", str(tmp_path / "out")]
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main([*argv, "--backend", "compiled"])
    assert code == 0, stderr.getvalue()
    lines = [line for line in stderr.getvalue().splitlines() if "backend:" in line]
    assert lines == ["pinadapt: backend: compiled"]
    summary = (tmp_path / "out" / "summary.json").read_text(encoding="utf-8")
    assert '"backend": "compiled"' in summary


def test_full_gain_matrix_lyapunov_and_decimated_log_across_a_payload(planar_2r: Robot) -> None:
    """A full Γ (V's term from Γ⁻¹) and log_every=7 across a payload: the Python rows."""
    from pinadapt.control.controller import SlotineLi

    ex = _arm(planar_2r, 0.4)
    p = ex.controller.n_params
    rng = np.random.default_rng(3)
    A = rng.normal(size=(p, p))
    Gamma = 0.5 * np.eye(p) + 0.01 * A @ A.T  # symmetric positive definite, not diagonal
    old = ex.controller
    new = SlotineLi(
        old.parameterization, Lambda=old.Lambda, K_D=old.K_D, Gamma=Gamma, lower=old.lower,
        upper=old.upper,
    )  # fmt: skip
    compiled, python = _both(dataclasses.replace(ex, controller=new), log_every=7)
    assert np.all(np.isfinite(compiled.lyapunov))
    assert compiled.t.size == python.t.size == 400 // 7 + 2  # every 7th step and the last
    _assert_same_run(compiled, python)


def test_divergence_at_the_python_loops_step() -> None:
    """A loop that blows up raises DivergenceError at the same time, with the same partial log."""
    from pinadapt import DivergenceError
    from pinadapt.control.controller import SlotineLi
    from pinadapt.lesson.parameterization import LessonParameterization

    ex = lesson_experiment(t_final=2.0)
    wild = SlotineLi(LessonParameterization(), Lambda=lesson.LAMBDA, K_D=2e4, Gamma=1e6)
    ex = dataclasses.replace(ex, controller=wild, dt=0.01)  # RK4 unstable at this step
    errors = []
    for backend in ("compiled", "python"):
        with pytest.raises(DivergenceError) as caught:
            ex.run(backend=backend)
        errors.append(caught.value)
    (a, b) = errors
    assert a.time == b.time
    assert a.quantity == b.quantity
    assert a.partial.t.size == b.partial.t.size > 0
    _assert_same_run(a.partial, b.partial)


def test_a_sampled_estimate_diverges_at_the_python_loops_instant() -> None:
    """A sampled loop whose estimate blows up stops at the same control instant, same log."""
    from pinadapt import DivergenceError, Sampling
    from pinadapt.control.controller import SlotineLi
    from pinadapt.lesson.parameterization import LessonParameterization

    ex = lesson_experiment(t_final=1.0)
    wild = SlotineLi(LessonParameterization(), Lambda=lesson.LAMBDA, K_D=lesson.K_D, Gamma=1e9)
    ex = dataclasses.replace(ex, controller=wild, sampling=Sampling(100.0))
    errors = []
    for backend in ("compiled", "python"):
        with pytest.raises(DivergenceError) as caught:
            ex.run(backend=backend)
        errors.append(caught.value)
    (a, b) = errors
    assert (a.time, a.quantity) == (b.time, b.quantity)
    _assert_same_run(a.partial, b.partial)


def test_interrupt_between_chunks_keeps_a_consistent_partial_log() -> None:
    """Ctrl-C (a KeyboardInterrupt from the progress callback) leaves the steps run so far."""
    from pinadapt import SimulationInterrupted
    from pinadapt.simulation import compiled as backend

    def interrupt(done: int, total: int) -> None:
        raise KeyboardInterrupt

    ex = physical_lesson_experiment(t_final=2 * backend.CHUNK * 1e-3)
    with pytest.raises(SimulationInterrupted) as caught:
        ex.run(backend="compiled", progress=interrupt)
    partial = caught.value.partial
    assert partial.summary.partial
    assert partial.summary.steps == backend.CHUNK
    assert partial.t.size == backend.CHUNK
    full = ex.run(backend="python")
    np.testing.assert_allclose(partial.theta_hat, full.theta_hat[: backend.CHUNK], rtol=1e-10)


def test_compiler_without_native_flags_falls_back_to_portable_code(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """A compiler that refuses -march=native still builds the loop (portable flags)."""
    real = subprocess.run(["sh", "-c", "command -v cc"], capture_output=True, text=True)
    wrapper = tmp_path / "cc-no-native"
    wrapper.write_text(
        '#!/bin/sh\nfor a in "$@"; do [ "$a" = -march=native ] && exit 1; done\n'
        f'echo "$@" >> {tmp_path / "calls"}\nexec {real.stdout.strip()} "$@"\n'
    )
    wrapper.chmod(0o755)
    monkeypatch.setenv("CC", str(wrapper))
    monkeypatch.setenv("PINADAPT_CACHE_DIR", str(tmp_path / "cache"))
    ex = lesson_experiment(t_final=0.05)
    _assert_same_run(*_both(ex))
    calls = (tmp_path / "calls").read_text()
    assert "-march=native" not in calls
    assert "-O2" in calls


def test_a_box_held_at_both_bounds(planar_2r: Robot) -> None:
    """A box of ±0.1 % around the prior, which the estimate reaches and rests on: same run.

    The projection at exactly a bound and the clip after each step match the Python loop's.
    """
    from pinadapt.control.controller import SlotineLi

    ex = _arm(planar_2r, 0.3)
    old = ex.controller
    prior = np.asarray(ex.theta_hat0, dtype=float)
    width = 1e-3 * np.abs(prior) + 1e-6
    new = SlotineLi(
        old.parameterization, Lambda=old.Lambda, K_D=old.K_D, law=old.law,
        lower=prior - width, upper=prior + width,
    )  # fmt: skip
    compiled, python = _both(dataclasses.replace(ex, controller=new))
    assert np.any(python.theta_hat == new.lower)
    assert np.any(python.theta_hat == new.upper)
    _assert_same_run(compiled, python)


def test_compile_time_is_reported_apart_from_the_wall_time(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """A first use reports its compile in compile_time_s and the printed line, not the wall time."""
    import contextlib
    import io
    import json

    from pinadapt.cli.main import main

    monkeypatch.setenv("PINADAPT_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr("pinadapt.codegen.cache._LOADED", {})
    runs = []
    for name in ("first", "second"):
        stdout, stderr = io.StringIO(), io.StringIO()
        argv = ["replay", "--physical", "--t-final", "0.2", "--out", str(tmp_path / name)]
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            assert main([*argv, "--backend", "compiled"]) == 0, stderr.getvalue()
        summary = json.loads((tmp_path / name / "summary.json").read_text(encoding="utf-8"))
        runs.append((summary, stdout.getvalue()))
    (first, printed), (second, again) = runs
    assert first["compile_time_s"] > first["wall_time_s"]  # compiling takes far longer
    line = next(x for x in printed.splitlines() if x.startswith("Simulated 0.2 s in"))
    assert line.endswith(
        f"s wall time (+ {first['compile_time_s']:.1f} s compiling the loop, cached for next time)"
    )
    assert second["compile_time_s"] is None
    assert "compiling" not in again


def test_runtime_inputs_share_one_compiled_loop(
    planar_2r: Robot, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """Another dt, payload or none, gains, trajectory or lyapunov=False: one compile, same runs."""
    monkeypatch.setenv("PINADAPT_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr("pinadapt.codegen.cache._LOADED", {})
    base = {"t_final": 0.3, "trajectory": "sines"}
    variants: list[tuple[dict[str, object], dict[str, object]]] = [
        ({}, {}),
        ({"dt": 2e-3}, {}),
        ({"payload_mass": 1.0, "payload_time": 0.15}, {}),
        ({"payload_mass": 2.5, "payload_time": 0.1, "payload_com": (0.05, 0.0, 0.02)}, {}),
        ({"bandwidth": 5.0, "damping_rate": 30.0, "adaptation_rate": 2.0}, {}),
        ({"amplitude": 0.3, "base_frequency": 0.9, "seed": 4}, {}),
        ({"payload_mass": 1.0}, {"lyapunov": False}),  # as `compare` runs
    ]
    messages: list[str] = []
    for settings, options in variants:
        ex = arm_experiment(planar_2r, **experiment_options({**base, **settings}))
        compiled = ex.run(backend="compiled", status=messages.append, **options)  # type: ignore[arg-type]
        assert compiled.summary.backend == "compiled"
        _assert_same_run(compiled, ex.run(backend="python", **options))  # type: ignore[arg-type]
    compiles = [m for m in messages if m.startswith("compiling")]
    assert len(compiles) == 4, compiles  # trajectory, stage, plant, engine: once each
