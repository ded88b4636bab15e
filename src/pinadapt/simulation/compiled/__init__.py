r"""The compiled backend of :func:`~pinadapt.simulation.simulate`: the same loop, in C.

The loop the Python path runs (controller and plant in each RK4 stage, configurations on
their manifold, :math:`\hat\theta` clipped after each step, every step's error and torque in
the statistics, logged rows with the Lyapunov function) is written once more as CasADi
expressions by the components themselves, generated as C, compiled with the system compiler
and run about 2000 steps per call; logs, statistics, divergence checks, Ctrl-C and progress
are handled between calls, so results equal the Python path's to round-off.

**The protocol.** A component is compiled when its class offers

``symbolic() -> (key, values, build)``

- ``key``: a hashable, ``repr``-stable description of everything baked into the code
  (structure, kinematics, which gains are diagonal...), part of the cache key;
- ``values``: the runtime numbers (gains, trajectory coefficients, true inertias, event
  times), changed without recompiling;
- ``build(P)``: given the CasADi symbols of ``values``, the compiled form, by role:

  * trajectory: ``desired(t) -> (q_d, qdot_d, qddot_d)``;
  * parameterisation: ``regressor(q, qdot, v, a)``, optionally ``split(q, x, y, a)``, and
    ``error(q, q_d)``;
  * plant: ``acceleration(t, q, qdot, tau)``, ``kinetic_energy(t, q, v)``,
    ``integrate(q, dq)``, ``angles(q)``;
  * controller: ``control(q, qdot, desired, theta_hat, regressor) -> (tau, theta_hat_dot,
    e, s)`` and ``clip(theta_hat)``.

``symbolic()`` raises ``NotImplementedError(reason)`` for a configuration it cannot express.
A component whose numeric methods are overridden below the class that defines ``symbolic``
is not compiled (its numbers could differ), nor is any :func:`simulate` option this backend
does not know: ``backend="auto"`` then runs the Python path and says why.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from .cache import CompileError

__all__ = ["CHUNK", "CompileError", "Plan", "prepare", "run"]

_NO_STATE = np.zeros(0)

#: Steps per call into the compiled loop (Ctrl-C, progress and logging happen between).
CHUNK = 2048

_NUMERIC = {
    "trajectory": ("__call__",),
    "parameterization": ("__call__", "split"),
    "plant": ("acceleration", "kinetic_energy", "integrate", "angles"),
    "controller": ("__call__", "error", "clip", "_project"),
    "law": ("rates", "lyapunov", "constrain", "project"),
}


class Plan:
    """A loop ready to compile: its parts, layout and a display name."""

    def __init__(self, parts: Any, layout: Any, name: str) -> None:
        self.parts, self.layout, self.name = parts, layout, name


def prepare(
    plant: Any,
    controller: Any,
    trajectory: Any,
    *,
    dt: float,
    lyapunov: bool,
    options: Mapping[str, object] | None = None,
) -> tuple[Plan | None, str | None]:
    """``(plan, None)`` when this backend covers the run, else ``(None, reason)``."""
    try:
        import casadi  # noqa: F401
    except ImportError:
        return None, "casadi is not installed (pip install 'pinadapt[fast]')"
    from .cache import CompilerMissingError, compiler

    try:
        compiler()
    except CompilerMissingError as error:
        return None, str(error)
    for option, value in (options or {}).items():
        return None, f"the option {option}={value!r} is not compiled"
    roles = {
        "trajectory": trajectory,
        "parameterization": controller.parameterization,
        "plant": plant,
        "controller": controller,
        "law": controller.law,
    }
    for role, component in roles.items():
        reason = _not_compiled(role, component)
        if reason is not None:
            return None, reason
    from .build import Layout, gather

    try:
        parts = gather(plant, controller, trajectory, dt)
    except NotImplementedError as error:
        return None, str(error)
    layout = Layout(
        nq=plant.nq, nv=plant.nv, p=controller.n_params, n_values=parts.values.size,
        lyapunov=lyapunov,
    )  # fmt: skip
    robot = getattr(plant, "robot", None)
    name = robot.name if robot is not None else type(plant).__name__
    return Plan(parts, layout, name), None


def _not_compiled(role: str, component: Any) -> str | None:
    """Why ``component`` cannot be compiled, or ``None``."""
    cls = type(component)
    label = f"the {role} {cls.__name__}"
    if role == "law":
        label = f"the adaptation law '{getattr(component, 'name', cls.__name__)}'"
    owner = _owner(cls, "symbolic")
    if owner is None:
        return f"{label} has no compiled form"
    for name in _NUMERIC[role]:
        if name in getattr(component, "__dict__", {}):
            return f"{label} has its own {name} on the instance"
        defined = _owner(cls, name)
        if defined is not None and defined is not owner and issubclass(defined, owner):
            return f"{label} overrides {name} without a compiled form"
    return None


def _owner(cls: type, name: str) -> type | None:
    for klass in cls.__mro__:
        if name in klass.__dict__:
            return klass
    return None


def run(
    plan: Plan,
    state: Any,
    plant: Any,
    controller: Any,
    *,
    steps: int,
    dt: float,
    log_every: int,
    progress: Callable[[int, int], None] | None,
    status: Callable[[str], None] | None,
    limit: float,
) -> None:
    """Run the loop, feeding ``state`` (the Python path's run record: log, stats, x, step).

    Raises:
        loop._DivergedError: As the Python loop, at the same step.
        PinadaptError: The compiled step failed.
    """
    from ...exceptions import PinadaptError
    from ..loop import _blown, _DivergedError
    from .cache import load

    library = load(plan.parts, plan.layout, name=plan.name, status=status)
    layout = plan.layout
    nq, n = layout.nq, layout.nv
    x = np.array(state.x, dtype=float)
    values = np.ascontiguousarray(plan.parts.values, dtype=float)
    rows = np.empty((min(CHUNK, steps + 1), layout.nrow))
    sink = _Sink(state, plant, controller, layout, steps=steps, dt=dt, log_every=log_every)
    limit_sq = limit * limit
    k = 0
    while k <= steps:
        count = min(CHUNK, steps + 1 - k)
        code, done = library.run(x, values, k, count, steps, limit_sq, rows)
        if code < 0:
            raise PinadaptError(f"the compiled step failed at step {k + done}")
        sink.consume(rows[:done], k)
        last = k + done - 1
        if code == 1:  # the torque of row `done` diverged: that step is not counted
            state.step, state.time = k + done, (k + done) * dt
            raise _DivergedError((k + done) * dt, "tau", rows[done, layout.column("tau")].copy())
        state.x = x.copy()
        if code == 2:
            state.step, state.time = last + 1, last * dt
            raise _DivergedError(last * dt + dt, *_blown(state.x, nq, n))
        state.step, state.time = (last if last == steps else last + 1), last * dt
        k += done
        if progress is not None and k <= steps:
            progress(k, steps)
    if progress is not None:
        progress(steps, steps)


class _Sink:
    """Turns compiled rows into the Python path's log rows and statistics."""

    def __init__(
        self, state: Any, plant: Any, controller: Any, layout: Any, *, steps: int, dt: float,
        log_every: int,
    ) -> None:  # fmt: skip
        self.state, self.plant, self.controller, self.layout = state, plant, controller, layout
        self.steps, self.dt, self.log_every = steps, dt, log_every
        self.events = np.sort(np.array(plant.event_times, dtype=float))
        self.truths: dict[int, np.ndarray | None] = {}

    def _truth(self, segment: int, t: float) -> np.ndarray | None:
        if segment not in self.truths:
            truth = self.plant.true_parameters(t, self.controller.parameterization)
            self.truths[segment] = None if truth is None else np.asarray(truth, dtype=float)
        return self.truths[segment]

    def consume(self, block: np.ndarray, k0: int) -> None:
        if block.shape[0] == 0:
            return
        layout, stats, log = self.layout, self.state.stats, self.state.log
        ks = np.arange(k0, k0 + block.shape[0])
        t = ks * self.dt
        e, tau = block[:, layout.column("e")], block[:, layout.column("tau")]
        after = t >= stats.event if stats.event is not None else np.zeros(t.shape, dtype=bool)
        squares = e * e
        stats.sq_after += squares[after].sum(axis=0)
        stats.sq_before += squares[~after].sum(axis=0)
        stats.count_after += int(np.count_nonzero(after))
        stats.count_before += int(after.size - np.count_nonzero(after))
        np.maximum(stats.peak_tau, np.abs(tau).max(axis=0), out=stats.peak_tau)

        keep = (ks % self.log_every == 0) | (ks == self.steps)
        chosen, times = block[keep], t[keep]
        m = chosen.shape[0]
        if m == 0:
            return
        i = log.size
        log.t[i : i + m] = times
        for name, column in (("q", "angles"), ("q_d", "q_d"), ("e", "e"), ("qdot", "qdot")):
            getattr(log, name)[i : i + m] = chosen[:, layout.column(column)]
        log.theta_hat[i : i + m] = theta = chosen[:, layout.column("theta")]
        log.tau[i : i + m] = chosen[:, layout.column("tau")]
        segments = np.searchsorted(self.events, times, side="right")
        for segment in np.unique(segments):
            where = np.flatnonzero(segments == segment)
            truth = self._truth(int(segment), float(times[where[0]]))
            if truth is None:
                continue
            log.theta_true[i + where] = truth
            if layout.lyapunov:
                law = self.controller.law
                rows = getattr(law, "lyapunov_rows", None)
                if rows is not None:
                    term = rows(theta[where], truth)
                else:  # one call per row (laws without internal state here)
                    term = np.array([law.lyapunov(th, truth, _NO_STATE) for th in theta[where]])
                energy = chosen[where, layout.column("ke")][:, 0]
                log.lyapunov[i + where] = energy + term
        log.size += m
