r"""The closed loop: fixed-step RK4 on the joint state, :math:`\hat\theta` and the law's state.

The controller and its adaptation law are evaluated inside every RK4 stage (continuous-time
adaptation, as the lesson); the law's internal state :math:`z` (filters, a gain matrix) is
integrated with the rest. Configurations are advanced with the plant's ``integrate``
(``pin.integrate``, so continuous joints stay on the unit circle), and :math:`\hat\theta` is
clipped to its box after each step; a law that integrates its estimate in its own coordinates
(``owns_estimate``, e.g. ``bregman``'s log-Cholesky chart) then sets it from its state. Logs
are preallocated (every ``log_every``-th step), so memory stays bounded on long runs; the
summary statistics use every step.

**Sampled mode** (``sampling=``, :mod:`pinadapt.simulation.sampled`): the same loop, but the
controller is the deployable :class:`~pinadapt.control.digital.DigitalController`, called
every :math:`h/dt` steps on the sensors' readings; its torque is held in between and RK4
integrates :math:`(q, \dot q)` alone (the estimate advances in discrete time inside the
controller). Without ``sampling`` the loop is the continuous-time one above, unchanged.
"""

from __future__ import annotations

import math
import operator
import os
import time as _time
from collections.abc import Callable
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
from .plant import Plant
from .result import RunLog, SimulationResult, Summary

__all__ = ["BACKENDS", "DIVERGENCE_LIMIT", "SimulationResult", "Summary", "simulate"]
from .sampled import SampledLoop
from .sensors import Sensors

#: |τ| [N·m] or |q̇| [rad/s] beyond which a run counts as diverged.
DIVERGENCE_LIMIT = 1e8
#: Most log rows by default (``log_every=None``): longer runs are decimated.
MAX_LOG_ROWS = 100_000
#: Backends of :func:`simulate`.
BACKENDS = ("auto", "compiled", "python")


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
    log_every: int | None = None,
    lyapunov: bool = True,
    progress: Callable[[int, int], None] | None = None,
    fast: bool = True,
    sampling: Sampling | None = None,
    sensors: Sensors | None = None,
    backend: str | None = None,
    status: Callable[[str], None] | None = None,
) -> SimulationResult:
    """Run the closed loop with fixed-step RK4.

    Args:
        plant: The true arm.
        controller: The adaptive controller.
        trajectory: Desired joint coordinates over time.
        theta_hat0: Initial estimate (clipped into the controller's box).
        t_final: Duration [s] (a whole number of steps: ``round(t_final / dt)``).
        dt: Step [s], > 0.
        q0: Initial configuration (size ``nq``); default the desired one at t = 0.
        qdot0: Initial velocity; default zero.
        log_every: Log every k-th step (the last step is always logged). Default: every
            step, decimated so that the log has at most ``MAX_LOG_ROWS`` rows (memory stays
            bounded on long runs; the summary statistics always use every step).
        lyapunov: Whether to evaluate V at logged steps (one kinetic-energy pass per row).
        progress: Called as ``progress(step, steps)`` about 200 times over the run: the
            Python loop at every ``max(1, steps // 200)``-th step and at the end (the compiled
            loop: after every chunk of steps, and at the end).
        fast: ``False`` forces the Python loop (as ``backend="python"``).
        backend: ``"compiled"``: the loop generated as C and compiled (cached; needs
            casadi, ``pip install 'pinadapt[fast]'``, and a C compiler); ``"python"``: the
            NumPy/Pinocchio loop; ``"auto"``: compiled where it covers the run, else Python
            (``summary.backend_reason`` says why). Both give the same results to round-off.
            Default: ``PINADAPT_BACKEND`` from the environment, else ``"auto"``.
        status: Called with one-line messages (the first-use compilation and its time);
            default: printed to stderr.
        sampling: Run the controller sampled at a control rate (the deployable
            :class:`~pinadapt.control.digital.DigitalController`; see the module docs);
            ``None``: continuous time, the controller in every RK4 stage.
        sensors: Position noise and encoder quantisation of the readings (sampled mode only).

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
    backend = _backend(backend, fast)
    dt = as_positive_float("dt", dt)
    t_final = as_finite_float("t_final", t_final)
    if t_final < 0:
        raise InvalidValueError("t_final", f"must be >= 0, got {t_final}")
    steps = round(t_final / dt)
    if t_final > 0 and steps == 0:
        raise InvalidValueError(
            "t_final", f"({t_final} s) is shorter than half a step (dt = {dt} s)"
        )
    if log_every is None:
        log_every = max(1, -(-steps // (MAX_LOG_ROWS - 1)))
    try:
        log_every = operator.index(log_every)
    except TypeError:
        raise InvalidValueError("log_every", f"must be a whole number, got {log_every!r}") from None
    if isinstance(log_every, bool) or log_every < 1:
        raise InvalidValueError("log_every", f"must be a whole number >= 1, got {log_every!r}")
    parameterization = controller.parameterization
    n, p = plant.nv, controller.n_params
    if parameterization.nv != n or trajectory.nv != n:
        raise DimensionError(
            "plant/controller/trajectory joints", (n,), (parameterization.nv, trajectory.nv)
        )
    theta = controller.clip(as_vector("theta_hat0", theta_hat0, p))
    desired0 = trajectory(0.0)
    if q0 is None:
        q = plant.integrate(_neutral(plant), desired0.q)
    else:
        q = as_vector("q0", q0, plant.nq)
    qdot = np.zeros(n) if qdot0 is None else as_vector("qdot0", qdot0, n)
    sampled = None
    if sampling is not None:
        sampled = SampledLoop(
            plant,
            controller,
            trajectory,
            sampling=sampling,
            sensors=sensors,
            theta_hat0=theta,
            dt=dt,
        )
    elif sensors is not None and not sensors.ideal:
        raise InvalidValueError("sensors", "need a control rate (sampling=Sampling(rate))")

    plan, fallback = None, None
    if backend != "python":
        from . import compiled

        plan, fallback = compiled.prepare(
            plant, controller, trajectory, dt=dt, lyapunov=lyapunov, options=_loop_options(
                sampled, controller
            ),
        )  # fmt: skip
        if plan is None and backend == "compiled":
            raise BackendError(fallback or "unavailable")
    if status is None:
        status = _print_status

    rows = steps // log_every + 1 + (1 if steps % log_every else 0)
    log = RunLog(rows, n, p, measured=sampled is not None and sampled.measuring)
    event = min(plant.event_times) if plant.event_times else None
    if sampled is None:
        state = controller.initial_state(theta, q, qdot)
        x0 = np.concatenate((q, qdot, theta, state))
    else:
        x0 = np.concatenate((q, qdot))
    run = _Run(log, _Stats(n, event), x0, q.shape[0], n)
    clock = _Clock()

    def finish(partial: bool, reason: str | None) -> SimulationResult:
        stats = run.stats
        extra: dict[str, object] = {}
        if sampled is not None:
            extra = sampled.statistics()
        elif controller.torque_limits is not None:
            extra["saturated_fraction"] = stats.saturated / max(
                1, stats.count_before + stats.count_after
            )
        return log.result(
            parameter_names=tuple(parameterization.names),
            event_times=tuple(plant.event_times),
            q_final=np.array(run.x[: run.nq], dtype=float),
            summary_args={
                "rms_before": _rms(stats.sq_before, stats.count_before),
                "rms_after": _rms(stats.sq_after, stats.count_after) if stats.count_after else None,
                "peak_tau": stats.peak_tau.copy(),
                "payload_time": event,
                "dt": dt,
                "steps": run.step,
                "partial": partial,
                "reason": reason,
                "wall_time_s": _time.perf_counter() - clock.start,
                **extra,
                "backend": "python" if plan is None else "compiled",
                "backend_reason": fallback,
                "compile_time_s": clock.compile_time,
            },
        )

    try:
        if plan is not None:
            try:
                clock.compile_time = compiled.compile_plan(plan, status)
                clock.start = _time.perf_counter()  # the wall time is the simulation's
                compiled.run(
                    plan, run, plant, controller, steps=steps, dt=dt, log_every=log_every,
                    progress=progress, status=status, limit=DIVERGENCE_LIMIT,
                )  # fmt: skip
            except compiled.CompileError as error:
                if backend == "compiled":
                    raise BackendError(str(error)) from None
                plan, fallback = None, str(error)
                clock.start, clock.compile_time = _time.perf_counter(), None
        if plan is None:
            _run_generic(
                run,
                plant,
                controller,
                trajectory,
                steps,
                dt,
                log_every,
                lyapunov,
                progress,
                sampled,
            )
    except _DivergedError as error:
        raise DivergenceError(
            error.time, error.what, _describe(error.values), finish(True, "diverged")
        ) from None
    except KeyboardInterrupt:
        raise SimulationInterrupted(run.time, finish(True, "interrupted")) from None
    return finish(False, None)


class _DivergedError(Exception):
    def __init__(self, time: float, what: str, values: FloatArray) -> None:
        self.time, self.what, self.values = time, what, np.asarray(values, dtype=float)


class _Clock:
    """When the simulation started and how long compiling its loop took (private)."""

    def __init__(self) -> None:
        self.start = _time.perf_counter()
        self.compile_time: float | None = None


class _Stats:
    """Statistics over every step (private): squared errors before/after the event, peaks."""

    def __init__(self, n: int, event: float | None) -> None:
        self.event = event
        self.sq_before, self.sq_after = np.zeros(n), np.zeros(n)
        self.count_before = self.count_after = 0
        self.peak_tau = np.zeros(n)
        self.saturated = 0  # steps with a joint at its torque limit (continuous time)

    def add(self, t: float, e: FloatArray, tau: FloatArray) -> None:
        if self.event is not None and t >= self.event:
            self.sq_after += e * e
            self.count_after += 1
        else:
            self.sq_before += e * e
            self.count_before += 1
        np.maximum(self.peak_tau, np.abs(tau), out=self.peak_tau)


class _Run:
    """The mutable state of a run (private): current state vector, step, time, log, stats."""

    def __init__(self, log: RunLog, stats: _Stats, x: FloatArray, nq: int, nv: int) -> None:
        self.log, self.stats, self.x, self.nq, self.nv = log, stats, x, nq, nv
        self.step, self.time = 0, 0.0


def _run_generic(
    run: _Run,
    plant: Plant,
    controller: SlotineLi,
    trajectory: Trajectory,
    steps: int,
    dt: float,
    log_every: int,
    lyapunov: bool,
    progress: Callable[[int, int], None] | None,
    sampled: SampledLoop | None = None,
) -> None:
    """The RK4 loop for any plant, controller and trajectory (continuous or sampled)."""
    parameterization = controller.parameterization
    nq, n = run.nq, run.nv
    every = max(1, steps // 200)
    h2, h6 = 0.5 * dt, dt / 6.0
    # The state x = [q, qdot, theta_hat, z] is one vector, so that each RK4 combination is one
    # vector operation; configurations of continuous joints go through plant.integrate. In
    # sampled mode x = [q, qdot]: the estimate lives in the deployable controller.
    advance = _advance_function(plant, nq, n)
    bounded, lower, upper = controller.bounded, controller.lower, controller.upper
    law = controller.law
    p = controller.n_params
    th_end = nq + n + p  # theta_hat is x[nq + n : th_end], the law's state x[th_end:]
    stateful = law.state_size() > 0
    owns_estimate = stateful and law.owns_estimate
    limits = controller.torque_limits
    limit_sq = DIVERGENCE_LIMIT**2
    cache: list[Any] = [None, None]  # one-entry cache of the trajectory: stages 2 and 3 share t

    def desired_at(time: float) -> Any:
        if cache[0] != time:
            cache[0], cache[1] = time, trajectory(time)
        return cache[1]

    def stage(time: float, state: FloatArray) -> FloatArray:
        qs, vs, ths, zs = state[:nq], state[nq : nq + n], state[nq + n : th_end], state[th_end:]
        out = controller(qs, vs, desired_at(time), ths, zs, time)
        accel = plant.acceleration(time, qs, vs, out.tau)
        return np.concatenate((vs, accel, out.theta_hat_dot, out.law_state_dot))

    def held_stage(time: float, state: FloatArray) -> FloatArray:  # sampled: torque held
        qs, vs = state[:nq], state[nq:]
        return np.concatenate((vs, plant.acceleration(time, qs, vs, held)))

    x = run.x
    held = np.zeros(n)
    for k in range(steps + 1):
        t = k * dt
        run.step, run.time = k, t
        desired = desired_at(t)
        if sampled is None:
            q, qdot, theta, z = x[:nq], x[nq : nq + n], x[nq + n : th_end], x[th_end:]
            out = controller(q, qdot, desired, theta, z, t)
            tau, e = out.tau, out.e
        else:
            q, qdot = x[:nq], x[nq:]
            if k % sampled.every == 0:  # a control instant
                sampled.sample(t, q, qdot, desired)
                estimate = sampled.digital.theta_hat
                if not float(estimate @ estimate) < limit_sq:
                    raise _DivergedError(t, "theta_hat", estimate)
            held, theta, z = sampled.tau, sampled.theta, sampled.state
            tau, e = held, controller.error(q, desired.q)
        if not float(tau @ tau) < limit_sq:  # also catches NaN
            raise _DivergedError(t, "tau", tau)
        run.stats.add(t, e, tau)
        if limits is not None and sampled is None and np.any(np.abs(tau) >= limits):
            run.stats.saturated += 1
        if k % log_every == 0 or k == steps:
            truth = plant.true_parameters(t, parameterization)
            V = math.nan
            if lyapunov and truth is not None:
                s = out.s if sampled is None else sampled.true_output(t, q, qdot, desired).s
                V = plant.kinetic_energy(t, q, s) + law.lyapunov(theta, truth, z)
            run.log.append(t, plant.angles(q), desired.q, e, qdot, theta, truth, tau, V)
            if sampled is not None and sampled.measuring:
                run.log.append_measured(sampled.q_measured, sampled.qdot_measured)
        if k == steps:
            break
        if progress is not None and k % every == 0:
            progress(k, steps)
        if sampled is not None:  # RK4 of the plant under the held torque
            k1 = np.concatenate((qdot, plant.acceleration(t, q, qdot, held)))
            k2 = held_stage(t + h2, advance(x, h2, k1))
            k3 = held_stage(t + h2, advance(x, h2, k2))
            k4 = held_stage(t + dt, advance(x, dt, k3))
            x = advance(x, h6, k1 + 2.0 * k2 + 2.0 * k3 + k4)
            run.x, run.step = x, k + 1
            if not float(x @ x) < limit_sq:
                raise _DivergedError(t + dt, *_blown(x, nq, n))
            continue
        # RK4; stage 1 reuses the evaluation logged above.
        k1 = np.concatenate(
            (qdot, plant.acceleration(t, q, qdot, tau), out.theta_hat_dot, out.law_state_dot)
        )
        k2 = stage(t + h2, advance(x, h2, k1))
        k3 = stage(t + h2, advance(x, h2, k2))
        k4 = stage(t + dt, advance(x, dt, k3))
        x = advance(x, h6, k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if bounded:
            estimate = x[nq + n : th_end]
            np.maximum(estimate, lower, out=estimate)
            np.minimum(estimate, upper, out=estimate)
        if stateful:
            x[th_end:] = law.constrain(x[nq + n : th_end], x[th_end:])
            if owns_estimate:  # the estimate its state stands for (e.g. bregman's chart)
                x[nq + n : th_end] = law.estimate(x[nq + n : th_end], x[th_end:])
        run.x, run.step = x, k + 1
        joint_and_estimate = x[:th_end]
        if not float(joint_and_estimate @ joint_and_estimate) < limit_sq:
            raise _DivergedError(t + dt, *_blown(joint_and_estimate, nq, n))
    if progress is not None:
        progress(steps, steps)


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


def _blown(x: FloatArray, nq: int, nv: int) -> tuple[str, FloatArray]:
    """Which part of the state blew up."""
    for name, part in (("q", x[:nq]), ("qdot", x[nq : nq + nv]), ("theta_hat", x[nq + nv :])):
        if not float(part @ part) < DIVERGENCE_LIMIT**2:
            return name, part
    return "state", x


def _neutral(plant: Plant) -> FloatArray:
    """The configuration whose joint coordinates are zero (the plant's neutral)."""
    robot = getattr(plant, "robot", None)
    return robot.neutral() if robot is not None else np.zeros(plant.nq)


def _loop_options(sampled: SampledLoop | None, controller: SlotineLi) -> dict[str, object]:
    """The loop options a run uses beyond the continuous loop (the compiled loop has none)."""
    options: dict[str, object] = {}
    if sampled is not None:
        options["control_rate"] = 1.0 / sampled.digital.period
    if controller.torque_limits is not None:
        options["torque_limits"] = controller.torque_limits.tolist()
    return options


def _backend(backend: str | None, fast: bool) -> str:
    """The backend to use (checked)."""
    if not fast:
        return "python"
    if backend is None:
        backend = os.environ.get("PINADAPT_BACKEND") or "auto"
    if backend not in BACKENDS:
        raise UnknownNameError("backend", backend, BACKENDS)
    return backend


def _print_status(message: str) -> None:
    import sys

    print(f"pinadapt: {message}", file=sys.stderr, flush=True)


def _rms(sum_sq: FloatArray, count: int) -> FloatArray:
    return np.sqrt(sum_sq / count) if count else np.full(sum_sq.shape, math.nan)


def _describe(vector: FloatArray) -> str:
    bad = ~np.isfinite(vector)
    if bad.any():
        return f"is not finite (components {np.flatnonzero(bad).tolist()})"
    return f"exploded (max |value| {float(np.max(np.abs(vector))):.3g})"
