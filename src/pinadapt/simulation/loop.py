r"""The closed loop: the arm, a control, fixed steps, logs and statistics.

One loop body serves every run. At each step the *control* gives the torque applied from now
and what is logged; the plant then advances one step ``dt`` under it; the control restores
what it keeps after a step. The control is one of two components:

- :class:`~pinadapt.simulation.continuous.ContinuousControl` (the default): the controller and
  its adaptation law in every RK4 stage, the estimate and the law's state integrated with the
  arm (continuous-time adaptation);
- :class:`~pinadapt.simulation.sampled.SampledControl` (``sampling=``): the deployable
  :class:`~pinadapt.control.digital.DigitalController` at its control instants on the sensors'
  readings, its torque held in between (zero-order hold), the estimate advancing inside it.

The plant advances by RK4 on ``x = [q, qdot, …]`` (configurations through the plant's
``integrate``, so continuous joints stay on the unit circle), or, for a plant that integrates
itself (``plant.step``, e.g. :class:`~pinadapt.simulation.mujoco_plant.MujocoPlant`) under a
held torque, by its own step. Logs are preallocated (every ``log_every``-th step), so memory
stays bounded on long runs; the summary statistics use every step. The compiled backend
(:mod:`pinadapt.simulation.compiled`) runs the same loop as generated C and fills the same
:class:`~pinadapt.simulation.records.RunRecord`.
"""

from __future__ import annotations

import math
import operator
import os
import time as _time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_finite_float, as_positive_float, as_vector
from ..control.controller import SlotineLi
from ..control.digital import Sampling
from ..control.trajectory import Trajectory
from ..exceptions import (
    BackendError,
    DimensionError,
    DivergenceError,
    InvalidValueError,
    SimulationInterrupted,
    UnknownNameError,
)
from ..settings import MAX_LOG_ROWS
from .continuous import ContinuousControl
from .plant import Plant
from .records import (
    DIVERGENCE_LIMIT,
    DivergedError,
    RunRecord,
    Statistics,
    check_state,
    check_torque,
)
from .result import RunLog, SimulationResult, Summary
from .sampled import SampledControl
from .sensors import Sensors

__all__ = [
    "BACKENDS",
    "DIVERGENCE_LIMIT",
    "MAX_LOG_ROWS",
    "RunOptions",
    "SimulationResult",
    "Summary",
    "simulate",
]

#: Backends of :func:`simulate`.
BACKENDS = ("auto", "compiled", "python")


@dataclass(frozen=True)
class RunOptions:
    """How a run is carried out and reported (not what is simulated).

    Attributes:
        log_every: Log every k-th step (the last step is always logged). Default: every
            step, decimated so that the log has at most
            :data:`~pinadapt.settings.MAX_LOG_ROWS` rows.
        lyapunov: Whether to evaluate V at logged steps (one kinetic-energy pass per row).
        progress: Called as ``progress(step, steps)`` about 200 times over the run: the
            Python loop at every ``max(1, steps // 200)``-th step and at the end (the compiled
            loop: after every chunk of steps, and at the end).
        backend: ``"compiled"``: the loop generated as C and compiled (cached; needs casadi
            and a C compiler); ``"python"``: the NumPy/Pinocchio loop; ``"auto"``: compiled
            where it covers the run, else Python (``summary.backend_reason`` says why). Both
            give the same results to round-off. Default: ``PINADAPT_BACKEND`` from the
            environment, else ``"auto"``.
        status: Called with one-line messages (the first-use compilation and its time);
            default: printed to stderr.
    """

    log_every: int | None = None
    lyapunov: bool = True
    progress: Callable[[int, int], None] | None = None
    backend: str | None = None
    status: Callable[[str], None] | None = None


#: Keywords of :func:`simulate` from earlier releases, now fields of :class:`RunOptions`.
_RUN_KEYWORDS = ("log_every", "lyapunov", "progress", "backend", "status")


# The loop's parts (arm, controller, motion), start, timing and sampling, and how it runs.
def simulate(
    plant: Plant,
    controller: SlotineLi,
    trajectory: Trajectory,
    *,
    theta_hat0: ArrayLike,
    t_final: float,
    dt: float,
    q0: ArrayLike | None = None,
    qdot0: ArrayLike | None = None,
    sampling: Sampling | None = None,
    sensors: Sensors | None = None,
    options: RunOptions | None = None,
    **legacy: Any,
) -> SimulationResult:
    """Run the closed loop.

    Args:
        plant: The true arm.
        controller: The adaptive controller.
        trajectory: Desired joint coordinates over time.
        theta_hat0: Initial estimate (clipped into the controller's box).
        t_final: Duration [s] (a whole number of steps: ``round(t_final / dt)``).
        dt: Step [s], > 0.
        q0: Initial configuration (size ``nq``); default the desired one at t = 0.
        qdot0: Initial velocity; default zero.
        sampling: Run the controller sampled at a control rate (the deployable
            :class:`~pinadapt.control.digital.DigitalController`; see the module docs);
            ``None``: continuous time, the controller in every RK4 stage.
        sensors: Position noise and encoder quantisation of the readings (sampled only).
        options: How the run is carried out: logging, Lyapunov function, progress, backend
            (:class:`RunOptions`).
        **legacy: ``log_every``, ``lyapunov``, ``progress``, ``backend``, ``status`` and
            ``fast`` of earlier releases, with a ``DeprecationWarning``.

    Returns:
        The logged run and its summary.

    Raises:
        DivergenceError: The state or torque became non-finite or exceeded
            ``DIVERGENCE_LIMIT``; ``error.partial`` holds the log so far.
        InvalidValueError: Bad inputs, e.g. a control period that is not a whole number of
            steps ``dt``, or inexact sensors without ``sampling``.
        SimulationInterrupted: Ctrl-C; ``error.partial`` holds the log so far.
        BackendError: ``backend="compiled"`` where it is not available; the message says why.
    """
    options = _run_options(options, legacy)
    dt = as_positive_float("dt", dt)
    steps = _steps(t_final, dt)
    log_every = _log_every(options.log_every, steps)
    _check_joints(plant, controller, trajectory)
    theta = controller.clip(as_vector("theta_hat0", theta_hat0, controller.n_params))
    q = _start(plant, trajectory, q0)
    qdot = np.zeros(plant.nv) if qdot0 is None else as_vector("qdot0", qdot0, plant.nv)
    control = _control(plant, controller, trajectory, sampling, sensors, theta, q, qdot, dt)
    record = _record(plant, controller, control, q, qdot, steps, log_every)
    engine = _Engine(plant, controller, trajectory, control, record, options, dt, steps)
    return engine.run(log_every)


def _run_options(options: RunOptions | None, legacy: dict[str, Any]) -> RunOptions:
    """``options``, with the keywords of earlier releases moved into it (deprecated)."""
    unknown = sorted(set(legacy) - {*_RUN_KEYWORDS, "fast"})
    if unknown:
        raise TypeError(f"simulate() got unexpected keyword(s) {', '.join(unknown)}")
    options = options if options is not None else RunOptions()
    if not legacy:
        return options
    warnings.warn(
        f"simulate's keywords {', '.join(legacy)} are deprecated and will be removed in the"
        " next release: pass options=RunOptions(...) (fast=False is backend='python')",
        DeprecationWarning,
        stacklevel=3,
    )
    moved = {k: v for k, v in legacy.items() if k in _RUN_KEYWORDS}
    if legacy.get("fast") is False:
        moved["backend"] = "python"
    return RunOptions(**{**options.__dict__, **moved})


def _steps(t_final: float, dt: float) -> int:
    t_final = as_finite_float("t_final", t_final)
    if t_final < 0:
        raise InvalidValueError("t_final", f"must be >= 0, got {t_final}")
    steps = round(t_final / dt)
    if t_final > 0 and steps == 0:
        raise InvalidValueError(
            "t_final", f"({t_final} s) is shorter than half a step (dt = {dt} s)"
        )
    return steps


def _log_every(log_every: int | None, steps: int) -> int:
    if log_every is None:
        return max(1, -(-steps // (MAX_LOG_ROWS - 1)))
    try:
        log_every = operator.index(log_every)
    except TypeError:
        raise InvalidValueError("log_every", f"must be a whole number, got {log_every!r}") from None
    if isinstance(log_every, bool) or log_every < 1:
        raise InvalidValueError("log_every", f"must be a whole number >= 1, got {log_every!r}")
    return log_every


def _check_joints(plant: Plant, controller: SlotineLi, trajectory: Trajectory) -> None:
    n = plant.nv
    if controller.parameterization.nv != n or trajectory.nv != n:
        raise DimensionError(
            "plant/controller/trajectory joints",
            (n,),
            (controller.parameterization.nv, trajectory.nv),
        )


def _start(plant: Plant, trajectory: Trajectory, q0: ArrayLike | None) -> FloatArray:
    """The initial configuration: ``q0``, else the desired one at t = 0."""
    if q0 is not None:
        return as_vector("q0", q0, plant.nq)
    robot = getattr(plant, "robot", None)
    neutral = robot.neutral() if robot is not None else np.zeros(plant.nq)
    return plant.integrate(neutral, trajectory(0.0).q)


def _control(
    plant: Plant,
    controller: SlotineLi,
    trajectory: Trajectory,
    sampling: Sampling | None,
    sensors: Sensors | None,
    theta: FloatArray,
    q: FloatArray,
    qdot: FloatArray,
    dt: float,
) -> ContinuousControl | SampledControl:
    """The component that closes the loop: continuous, or sampled at ``sampling``."""
    if sampling is not None:
        return SampledControl(
            plant, controller, trajectory, sampling=sampling, sensors=sensors,
            theta_hat0=theta, dt=dt,
        )  # fmt: skip
    if sensors is not None and not sensors.ideal:
        raise InvalidValueError("sensors", "need a control rate (sampling=Sampling(rate))")
    return ContinuousControl(controller, theta, q, qdot)


def _record(
    plant: Plant,
    controller: SlotineLi,
    control: ContinuousControl | SampledControl,
    q: FloatArray,
    qdot: FloatArray,
    steps: int,
    log_every: int,
) -> RunRecord:
    """The run's record: the preallocated log, the statistics and ``x = [q, qdot, …]``."""
    n, p = plant.nv, controller.n_params
    rows = steps // log_every + 1 + (1 if steps % log_every else 0)
    log = RunLog(rows, n, p, measured=control.measuring)
    event = min(plant.event_times) if plant.event_times else None
    x0 = np.concatenate((q, qdot, control.state0))
    return RunRecord(log, Statistics(n, event), x0, q.shape[0], n)


class _Engine:
    """One run: the backend chosen, the loop run, the result assembled (private)."""

    def __init__(
        self,
        plant: Plant,
        controller: SlotineLi,
        trajectory: Trajectory,
        control: ContinuousControl | SampledControl,
        record: RunRecord,
        options: RunOptions,
        dt: float,
        steps: int,
    ) -> None:
        self.plant, self.controller, self.trajectory = plant, controller, trajectory
        self.control, self.record, self.options = control, record, options
        self.dt, self.steps = dt, steps
        self.backend = _backend(options.backend)
        self.status = options.status or print_status
        self.plan: Any = None
        self.fallback: str | None = None
        self.start = _time.perf_counter()
        self.compile_time: float | None = None

    def run(self, log_every: int) -> SimulationResult:
        """Simulate; a divergence or Ctrl-C leaves the partial result in the error."""
        self._prepare()
        try:
            if self.plan is not None:
                self._run_compiled(log_every)
            if self.plan is None:
                self.start = _time.perf_counter()
                _loop(self, log_every)
        except DivergedError as error:
            raise DivergenceError(
                error.time,
                error.what,
                _describe(error.what, error.values),
                self._result(True, "diverged"),
            ) from None
        except KeyboardInterrupt:
            raise SimulationInterrupted(
                self.record.time, self._result(True, "interrupted")
            ) from None
        return self._result(False, None)

    def _prepare(self) -> None:
        if self.backend == "python":
            return
        from . import compiled

        self.plan, self.fallback = compiled.prepare(
            self.plant, self.controller, self.trajectory, dt=self.dt,
            lyapunov=self.options.lyapunov, control=self.control,
        )  # fmt: skip
        if self.plan is None and self.backend == "compiled":
            raise BackendError(self.fallback or "unavailable")

    def _run_compiled(self, log_every: int) -> None:
        from . import compiled

        try:
            self.compile_time = compiled.compile_plan(self.plan, self.status)
            self.start = _time.perf_counter()  # the wall time is the simulation's
            compiled.run(
                self.plan, self.record, self.plant, self.controller, steps=self.steps,
                dt=self.dt, log_every=log_every, progress=self.options.progress,
                status=self.status, limit=DIVERGENCE_LIMIT, control=self.control,
            )  # fmt: skip
        except compiled.CompileError as error:
            if self.backend == "compiled":
                raise BackendError(str(error)) from None
            self.plan, self.fallback, self.compile_time = None, str(error), None

    def _result(self, partial: bool, reason: str | None) -> SimulationResult:
        record, stats = self.record, self.record.stats
        return record.log.result(
            parameter_names=tuple(self.controller.parameterization.names),
            event_times=tuple(self.plant.event_times),
            q_final=np.array(record.x[: record.nq], dtype=float),
            summary_args={
                "rms_before": _rms(stats.sq_before, stats.count_before),
                "rms_after": _rms(stats.sq_after, stats.count_after) if stats.count_after else None,
                "peak_tau": stats.peak_tau.copy(),
                "payload_time": stats.event,
                "dt": self.dt,
                "steps": record.step,
                "partial": partial,
                "reason": reason,
                "wall_time_s": _time.perf_counter() - self.start,
                **self.control.statistics(stats.count),
                "backend": "python" if self.plan is None else "compiled",
                "backend_reason": self.fallback,
                "compile_time_s": self.compile_time,
            },
        )


def _loop(engine: _Engine, log_every: int) -> None:
    """The loop body, for any plant, control and trajectory."""
    plant, control, record = engine.plant, engine.control, engine.record
    parameterization, law = engine.controller.parameterization, engine.controller.law
    nq, n, steps, dt = record.nq, record.nv, engine.steps, engine.dt
    desired_at = _cached(engine.trajectory)
    advance = _stepper(plant, control, desired_at, nq, n, dt)
    progress, every = engine.options.progress, max(1, steps // 200)
    lyapunov = engine.options.lyapunov
    x = record.x
    for k in range(steps + 1):
        t = k * dt
        record.step, record.time = k, t
        desired = desired_at(t)
        q, qdot, extra = x[:nq], x[nq : nq + n], x[nq + n :]
        now = control.start(k, t, q, qdot, extra, desired)
        check_torque(t, now.tau)
        record.stats.add(t, now.e, now.tau)
        control.tally(now.tau)
        if k % log_every == 0 or k == steps:
            truth = plant.true_parameters(t, parameterization)
            V = math.nan
            if lyapunov and truth is not None:
                s = control.s(t, q, qdot, desired)
                V = plant.kinetic_energy(t, q, s) + law.lyapunov(now.theta, truth, now.z)
            record.log.append(t, plant.angles(q), desired.q, now.e, qdot, now.theta, truth,
                              now.tau, V)  # fmt: skip
            if control.measuring:
                record.log.append_measured(control.q_measured, control.qdot_measured)  # type: ignore[union-attr]
        if k == steps:
            break
        if progress is not None and k % every == 0:
            progress(k, steps)
        x = advance(t, x, now)
        checked = control.end_step(x, nq, n)
        record.x, record.step = x, k + 1
        check_state(t + dt, x[:checked], nq, n)
    if progress is not None:
        progress(steps, steps)


def _cached(trajectory: Trajectory) -> Callable[[float], Any]:
    """``trajectory`` with a one-entry cache: RK4's stages 2 and 3 share their time."""
    cache: list[Any] = [None, None]

    def desired_at(time: float) -> Any:
        if cache[0] != time:
            cache[0], cache[1] = time, trajectory(time)
        return cache[1]

    return desired_at


def _stepper(
    plant: Plant,
    control: ContinuousControl | SampledControl,
    desired_at: Callable[[float], Any],
    nq: int,
    nv: int,
    dt: float,
) -> Callable[[float, FloatArray, Any], FloatArray]:
    """``step(t, x, now)``: the state after one step ``dt`` from ``x`` under ``now``.

    RK4 on ``x`` (stage 1 reuses the control's evaluation at the step's start), or the plant's
    own step when it integrates itself and the control holds its torque (no state in ``x``).
    """
    own_step = getattr(plant, "step", None)
    if own_step is not None and control.state0.size == 0:

        def plant_step(t: float, x: FloatArray, now: Any) -> FloatArray:
            q_next, qdot_next = own_step(t, x[:nq], x[nq:], now.tau, dt)
            return np.concatenate((q_next, qdot_next))

        return plant_step
    move = _advance_function(plant, nq, nv)
    h2, h6 = 0.5 * dt, dt / 6.0

    def stage(time: float, state: FloatArray) -> FloatArray:
        qs, vs, extra = state[:nq], state[nq : nq + nv], state[nq + nv :]
        tau, rate = control.rates(time, qs, vs, extra, desired_at(time))
        return np.concatenate((vs, plant.acceleration(time, qs, vs, tau), rate))

    def rk4(t: float, x: FloatArray, now: Any) -> FloatArray:
        q, qdot = x[:nq], x[nq : nq + nv]
        k1 = np.concatenate((qdot, plant.acceleration(t, q, qdot, now.tau), now.rate))
        k2 = stage(t + h2, move(x, h2, k1))
        k3 = stage(t + h2, move(x, h2, k2))
        k4 = stage(t + dt, move(x, dt, k3))
        return move(x, h6, k1 + 2.0 * k2 + 2.0 * k3 + k4)

    return rk4


def _advance_function(
    plant: Plant, nq: int, nv: int
) -> Callable[[FloatArray, float, FloatArray], FloatArray]:
    """``advance(x, h, k)``: the state ``x`` moved by ``h·k`` (configurations on their manifold)."""
    if nq == nv and not hasattr(plant, "robot"):
        return lambda x, h, k: x + h * k

    robot = getattr(plant, "robot", None)
    if nq == nv and robot is not None and all(j.kind != "continuous" for j in robot.joints):
        return lambda x, h, k: x + h * k

    def advance(x: FloatArray, h: float, k: FloatArray) -> FloatArray:
        out = np.empty_like(x)
        out[nq:] = x[nq:] + h * k[nv:]
        out[:nq] = plant.integrate(x[:nq], h * k[:nv])
        return out

    return advance


def _backend(backend: str | None) -> str:
    """The backend to use (checked)."""
    if backend is None:
        backend = os.environ.get("PINADAPT_BACKEND") or "auto"
    if backend not in BACKENDS:
        raise UnknownNameError("backend", backend, BACKENDS)
    return backend


def print_status(message: str) -> None:
    import sys

    print(f"pinadapt: {message}", file=sys.stderr, flush=True)


def _rms(sum_sq: FloatArray, count: int) -> FloatArray:
    return np.sqrt(sum_sq / count) if count else np.full(sum_sq.shape, math.nan)


def _describe(what: str, vector: FloatArray) -> str:
    if what == "law":
        return "could not be solved (its linear system is singular: the estimate blew up)"
    bad = ~np.isfinite(vector)
    if bad.any():
        return f"is not finite (components {np.flatnonzero(bad).tolist()})"
    return f"exploded (max |value| {float(np.max(np.abs(vector))):.3g})"
