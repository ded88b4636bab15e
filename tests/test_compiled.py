"""The compiled backend: the Python loop's numbers, fallbacks with reasons, the shared cache."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pinadapt import BackendError, Robot, arm_experiment, lesson
from pinadapt.lesson.experiment import lesson_experiment, physical_lesson_experiment
from pinadapt.lesson.trajectory import LessonTrajectory
from pinadapt.scenario import experiment_options
from pinadapt.simulation.experiment import Experiment
from pinadapt.simulation.loop import SimulationResult
from pinadapt.simulation.options import PayloadOptions
from pinadapt.simulation.plant import PinocchioPlant

pytest.importorskip("casadi")

FIELDS = ("t", "q", "q_d", "e", "qdot", "theta_hat", "theta_true", "tau", "lyapunov")


def _both(ex: Experiment, **kwargs: object) -> tuple[SimulationResult, SimulationResult]:
    compiled = ex.run(backend="compiled", **kwargs)  # type: ignore[arg-type]
    python = ex.run(backend="python", **kwargs)  # type: ignore[arg-type]
    assert compiled.summary.backend == "compiled"
    assert python.summary.backend == "python"
    return compiled, python


def _assert_same_run(a: SimulationResult, b: SimulationResult, rtol: float = 1e-10) -> None:
    """Every logged column, the final state and the summary agree to ``rtol`` (relative)."""
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        np.testing.assert_array_equal(np.isfinite(x), np.isfinite(y), err_msg=name)
        finite = np.isfinite(y)
        scale = max(1e-300, float(np.max(np.abs(y[finite])))) if finite.any() else 1.0
        assert np.max(np.abs(x[finite] - y[finite]), initial=0.0) <= rtol * scale, name
    np.testing.assert_allclose(a.q_final, b.q_final, rtol=rtol, atol=rtol)
    s, t = a.summary, b.summary
    for name in ("rms_before", "peak_tau", "theta_hat_final"):
        np.testing.assert_allclose(getattr(s, name), getattr(t, name), rtol=rtol)
    if t.rms_after is None:
        assert s.rms_after is None
    else:
        np.testing.assert_allclose(s.rms_after, t.rms_after, rtol=rtol)
    assert (s.steps, s.t_final, s.payload_time) == (t.steps, t.t_final, t.payload_time)
    if t.lyapunov_max_rise is None:
        assert s.lyapunov_max_rise is None
    else:
        assert s.lyapunov_max_rise == pytest.approx(t.lyapunov_max_rise, rel=1e-6, abs=1e-12)


def _arm(robot: Robot, t_final: float = 0.3) -> Experiment:
    """``arm_experiment`` with a payload halfway (short, to bound compile and test time)."""
    return arm_experiment(
        robot,
        t_final=t_final,
        payload=PayloadOptions(mass=1.0, time=0.5 * t_final, com=(0.05, 0.0, 0.02)),
    )


def test_lesson_replay_equals_the_python_loop() -> None:
    """The lesson's θ-space loop, through its θ step at 3 s, equals the Python loop's run."""
    _assert_same_run(*_both(lesson_experiment(t_final=3.5)))


def test_physical_2r_with_payload_event(planar_2r: Robot) -> None:
    """The 2R through Pinocchio, a payload attached mid-run: same run as the Python loop."""
    _assert_same_run(*_both(_arm(planar_2r, 0.5)))


@pytest.mark.parametrize("name", ["panda", "ur5", "kinova"])
def test_arms_equal_the_python_loop(name: str, request: pytest.FixtureRequest) -> None:
    """Panda, UR5 and kinova (continuous joints) with a payload: same run to 1e-10."""
    robot = request.getfixturevalue(name)
    compiled, python = _both(_arm(robot))
    assert compiled.summary.rms_after is not None
    _assert_same_run(compiled, python)


def test_decimated_log_and_no_lyapunov() -> None:
    """log_every and lyapunov=False give the Python loop's rows too."""
    _assert_same_run(*_both(physical_lesson_experiment(t_final=0.5), log_every=7, lyapunov=False))


def test_auto_says_which_ran(monkeypatch: pytest.MonkeyPatch) -> None:
    """Backend "auto" runs compiled where it can, and the result says so."""
    monkeypatch.delenv("PINADAPT_BACKEND")
    result = lesson_experiment(t_final=0.1).run()
    assert result.summary.backend == "compiled"
    assert result.summary.backend_reason is None


def test_missing_compiler_falls_back(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """Without a compiler auto runs Python and says why; compiled raises BackendError."""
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


def test_unknown_backend_is_refused() -> None:
    """A misspelt backend lists the valid ones."""
    with pytest.raises(Exception, match="compiled"):
        lesson_experiment(t_final=0.05).run(backend="compield")


def test_gain_values_do_not_recompile(compiled_cache: Path) -> None:
    """New gain values reuse the compiled loop; a full gain matrix is a new structure."""
    ex = lesson_experiment(t_final=0.05)
    ex.run(backend="compiled")
    before = sorted(compiled_cache.glob("loop-*.so"))
    from pinadapt.control.controller import SlotineLi
    from pinadapt.lesson.parameterization import LessonParameterization

    def with_gains(Lambda: object) -> Experiment:
        new = SlotineLi(
            LessonParameterization(), Lambda=Lambda, K_D=lesson.K_D, Gamma=lesson.GAMMA,
            lower=lesson.THETA_MIN, upper=lesson.THETA_MAX,
        )  # fmt: skip
        return dataclasses.replace(ex, controller=new)

    _assert_same_run(*_both(with_gains(np.diag([7.0, 3.0]))))
    assert sorted(compiled_cache.glob("loop-*.so")) == before
    _assert_same_run(*_both(with_gains([[5.0, 0.5], [0.5, 5.0]])))
    assert len(list(compiled_cache.glob("loop-*.so"))) == len(before) + 1


_CHILD = """
import sys
from pinadapt.lesson.experiment import lesson_experiment
from pinadapt.lesson.plant import LessonPlant
from pinadapt.scenario import experiment_options
from pinadapt.simulation.options import PayloadOptions
from pinadapt.simulation.plant import PinocchioPlant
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
    assert len(files) == 1, files
    assert files[0].endswith(".so")


@pytest.mark.parametrize(
    ("options", "fragment"),
    [({"law": "composite"}, "composite"), ({"leakage": 0.1}, "law")],
)
def test_uncovered_options_fall_back(options: dict[str, object], fragment: str) -> None:
    """Laws, robust modifications and parameterisations without a compiled form run Python."""
    ex = physical_lesson_experiment(t_final=0.02, **options)  # type: ignore[arg-type]
    result = ex.run(backend="auto")
    assert result.summary.backend == "python"
    assert fragment in (result.summary.backend_reason or "")
    with pytest.raises(BackendError):
        ex.run(backend="compiled")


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
    """A full Γ (V's term in C from Γ⁻¹) and log_every=7 across a payload: the Python rows."""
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


def test_generic_law_path_and_a_box_held_at_both_bounds(planar_2r: Robot) -> None:
    """A compiled law without Yᵀs products (the controller's Y path) in a box whose bounds bind.

    The box is ±0.1 % around the prior, so the estimate reaches and rests on both of its
    bounds: the projection at exactly a bound and the clip after each step match the Python
    loop's.
    """
    from types import SimpleNamespace

    from pinadapt.control.adaptation import Gradient
    from pinadapt.control.controller import SlotineLi

    class _PlainGradient(Gradient):
        """The gradient law whose compiled form only has ``rates(Y, s, θ̂)``."""

        def symbolic(self):  # type: ignore[no-untyped-def]
            key, values, build = super().symbolic()

            def plain(P):  # type: ignore[no-untyped-def]
                form = build(P)
                return SimpleNamespace(rates=form.rates, lyapunov=form.lyapunov)

            return ("plain", key), values, plain

    ex = _arm(planar_2r, 0.3)
    old = ex.controller
    prior = np.asarray(ex.theta_hat0, dtype=float)
    width = 1e-3 * np.abs(prior) + 1e-6
    new = SlotineLi(
        old.parameterization, Lambda=old.Lambda, K_D=old.K_D, law=_PlainGradient(old.Gamma),
        lower=prior - width, upper=prior + width,
    )  # fmt: skip
    compiled, python = _both(dataclasses.replace(ex, controller=new))
    held_low = np.any(python.theta_hat == new.lower, axis=0)
    held_high = np.any(python.theta_hat == new.upper, axis=0)
    assert held_low.any()
    assert held_high.any()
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
    monkeypatch.setattr("pinadapt.simulation.compiled.cache._LOADED", {})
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
    monkeypatch.setattr("pinadapt.simulation.compiled.cache._LOADED", {})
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
    assert sum(m.startswith("compiling") for m in messages) == 1, messages
    assert len(list((tmp_path / "cache").glob("loop-*.so"))) == 1


def test_armature_damping_and_known_armature_torque(arm3: Robot) -> None:
    """An MJCF arm: plant armature and damping, the model's armature as known torque: same run."""
    payload = PayloadOptions(mass=0.5, time=0.15, link="tool")
    ex = arm_experiment(arm3, t_final=0.3, trajectory="sines", payload=payload)
    damped = PinocchioPlant(arm3, ex.plant.events)  # the file's damping (the model's plant: none)
    ex = dataclasses.replace(ex, plant=damped)
    assert np.any(ex.plant.damping)
    assert ex.controller._known is not None  # the model's armature, compiled too
    _assert_same_run(*_both(ex))
