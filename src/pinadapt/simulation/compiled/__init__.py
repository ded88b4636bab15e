r"""The compiled backend of :func:`~pinadapt.simulation.loop.simulate`: the same loop, in C.

The loop the Python path runs (controller and plant in each RK4 stage, configurations on
their manifold, :math:`\hat\theta` clipped after each step, every step's error and torque in
the statistics, logged rows with the Lyapunov function) is written once more as CasADi
expressions by the components themselves, generated as C, compiled with the system compiler
and run about 2000 steps per call. The C loop also keeps the statistics, checks divergence
and writes the logged rows straight into the log; Ctrl-C and progress are handled between
calls. Results equal the Python path's to round-off.

**The protocol.** A component is compiled when its class offers

``symbolic() -> (key, values, build)``

- ``key``: a hashable, ``repr``-stable description of everything baked into the code
  (structure, kinematics, which gains are diagonal...), part of the cache key;
- ``values``: the runtime numbers (gains, trajectory coefficients, true inertias, event
  times), changed without recompiling; a plant pads its payload segments to at least
  :data:`MIN_SEGMENTS` (events at :math:`+\infty`), so that a run without a payload and one
  with a payload share a loop;
- ``build(P)``: given the CasADi symbols of ``values``, the compiled form, by role:

  * trajectory: ``desired(t) -> (q_d, qdot_d, qddot_d)``;
  * parameterisation: ``regressor(q, qdot, v, a)``, optionally ``split(q, x, y, a)`` and
    ``products(q, x, y, a, theta, s) -> (Y theta, Y^T s)`` (then the controller never forms
    :math:`Y`), and ``error(q, q_d)``;
  * plant: ``acceleration(t, q, qdot, tau)``, ``kinetic_energy(t, q, v)``,
    ``integrate(q, dq)``, ``angles(q)``;
  * controller: ``control(q, qdot, desired, theta_hat, regressor) -> (tau, theta_hat_dot,
    e, s)``, ``clip(theta_hat)`` and ``lyapunov(theta_hat, theta_true)`` (the law's term);
  * law: ``rates(Y, s, theta_hat)``, optionally ``rates_from(Y^T s, theta_hat)``, and
    ``lyapunov(theta_hat, theta_true)``.

``symbolic()`` raises ``NotImplementedError(reason)`` for a configuration it cannot express.
A component whose numeric methods are overridden below the class that defines ``symbolic``
is not compiled (its numbers could differ), nor is any :func:`simulate` option this backend
does not know: ``backend="auto"`` then runs the Python path and says why.

The step ``dt`` is the first runtime value, and the Lyapunov function is in every logged row
whose true parameters are known (``lyapunov=False`` only blanks it, at the cost of one
kinetic energy per step), so neither a new step nor ``lyapunov`` compiles the loop again.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from .cache import CompileError, load

__all__ = ["CHUNK", "MIN_SEGMENTS", "CompileError", "Plan", "compile_plan", "prepare", "run"]

#: Steps per call into the compiled loop (Ctrl-C, progress and logging happen between).
CHUNK = 2048
#: Fewest payload segments a compiled loop is built for (the unused ones start at +inf).
MIN_SEGMENTS = 2

_NUMERIC = {
    "trajectory": ("__call__",),
    "parameterization": ("__call__", "split"),
    "plant": ("acceleration", "kinetic_energy", "integrate", "angles"),
    "controller": ("__call__", "error", "clip", "_project"),
    "law": ("rates", "lyapunov", "constrain", "project"),
}


class Plan:
    """A loop ready to compile: its parts, layout, display name and runtime values.

    ``values`` is ``P``: the components' values then, when known, the payload events' times
    and the true parameters of each segment (``truths``, padded to :data:`MIN_SEGMENTS`), from
    which the compiled loop evaluates :math:`V` and the log's :math:`\\theta`; ``lyapunov``:
    whether the log keeps :math:`V`.
    """

    def __init__(
        self, parts: Any, layout: Any, name: str, values: np.ndarray,
        truths: list[np.ndarray] | None, lyapunov: bool = True,
    ) -> None:  # fmt: skip
        self.parts, self.layout, self.name = parts, layout, name
        self.values, self.truths, self.lyapunov = values, truths, lyapunov
        self.library: Any = None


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
    truths = _truths(plant, controller.parameterization)
    values = parts.values
    if truths is not None:
        events = [float(t) for t in plant.event_times]
        while len(truths) < MIN_SEGMENTS:  # a segment that never starts
            events.append(math.inf)
            truths.append(truths[-1])
        values = np.concatenate((values, np.array(events, dtype=float), *truths))
    layout = Layout(
        nq=plant.nq, nv=plant.nv, p=controller.n_params, n_values=values.size,
        lyapunov=truths is not None, segments=0 if truths is None else len(truths),
    )  # fmt: skip
    robot = getattr(plant, "robot", None)
    name = robot.name if robot is not None else type(plant).__name__
    return Plan(parts, layout, name, values, truths, lyapunov), None


def _truths(plant: Any, parameterization: Any) -> list[np.ndarray] | None:
    """The true parameters of each payload segment (``None`` if the plant cannot say)."""
    events = sorted(float(t) for t in plant.event_times)
    if list(plant.event_times) != events:
        return None  # the truth block assumes sorted events (the plant sorts its own)
    truths = []
    for start in (0.0, *events):
        truth = plant.true_parameters(start, parameterization)
        if truth is None:
            return None
        truths.append(np.asarray(truth, dtype=float).ravel())
    return truths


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


def compile_plan(plan: Plan, status: Callable[[str], None] | None) -> float | None:
    """Load ``plan``'s compiled loop, compiling it first if no cache holds it.

    Returns:
        The seconds spent generating and compiling the loop, ``None`` when it was loaded
        (from this process or the cache).

    Raises:
        CompileError: It could not be compiled or loaded.
    """
    plan.library, seconds = load(plan.parts, plan.layout, name=plan.name, status=status)
    return seconds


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

    The compiled loop writes the logged rows straight into one table whose columns become the
    log's arrays, and keeps the statistics itself; between chunks of :data:`CHUNK` steps this
    function only updates the run record (so Ctrl-C and a divergence leave it consistent).

    Raises:
        DivergedError: As the Python loop, at the same step.
        PinadaptError: The compiled step failed.
    """
    from ...exceptions import PinadaptError
    from ..records import DivergedError, blown

    if plan.library is None:
        compile_plan(plan, status)
    library, layout = plan.library, plan.layout
    nq, n = layout.nq, layout.nv
    x = np.array(state.x, dtype=float)
    values = np.ascontiguousarray(plan.values, dtype=float)
    log, stats = state.log, state.stats
    table = _log_table(log, plan, steps=steps, dt=dt, log_every=log_every)
    row = np.zeros(layout.nrow)
    acc = np.zeros(3 * n + 2)
    event_k = _first_step_at(stats.event, dt, steps)
    limit_sq = limit * limit
    k = 0
    while k <= steps:
        code, done = library.run(
            x, values, k, CHUNK, last=steps, limit_sq=limit_sq, every=log_every,
            event_k=event_k, log=table, row=row, acc=acc,
        )  # fmt: skip
        if code < 0:
            raise PinadaptError(f"the compiled step failed at step {k + done}")
        last = k + done - 1  # the last step counted
        stats.sq_before[:], stats.sq_after[:] = acc[:n], acc[n : 2 * n]
        stats.peak_tau[:] = acc[2 * n : 3 * n]
        stats.count_before, stats.count_after = int(acc[3 * n]), int(acc[3 * n + 1])
        log.size = _logged(last, log_every, steps)
        if code == 1:  # the torque of step k + done diverged: that step is not counted
            state.step, state.time = k + done, (k + done) * dt
            raise DivergedError((k + done) * dt, "tau", row[layout.column("tau")].copy())
        state.x = x.copy()
        if code == 2:
            state.step, state.time = last + 1, last * dt
            raise DivergedError(last * dt + dt, *blown(state.x, nq, n))
        state.step, state.time = (last if last == steps else last + 1), last * dt
        k += done
        if progress is not None and k <= steps:
            progress(k, steps)
    if progress is not None:
        progress(steps, steps)


def _first_step_at(event: float | None, dt: float, steps: int) -> int:
    """The first step ``k`` with ``k·dt >= event`` (as the Python loop's statistics)."""
    if event is None:
        return steps + 1
    k = max(0, math.floor(event / dt) - 2)
    while k * dt < event and k <= steps:
        k += 1
    return k


def _logged(last: int, every: int, steps: int) -> int:
    """How many log rows the steps ``0 … last`` fill."""
    if last < 0:
        return 0
    return last // every + 1 + (1 if last == steps and steps % every else 0)


def _log_table(log: Any, plan: Plan, *, steps: int, dt: float, log_every: int) -> np.ndarray:
    """One table for the compiled loop's rows; ``log``'s arrays become views of its columns.

    The times and true parameters of every logged row are known before the run, so they are
    filled here (the Python loop writes the same numbers row by row).
    """
    layout = plan.layout
    ks = np.arange(0, steps + 1, log_every)
    if steps % log_every:
        ks = np.append(ks, steps)
    table = np.empty((ks.size, layout.nrow))
    for name, column in (("q", "angles"), ("q_d", "q_d"), ("e", "e"), ("qdot", "qdot")):
        setattr(log, name, table[:, layout.column(column)])
    log.theta_hat, log.tau = table[:, layout.column("theta")], table[:, layout.column("tau")]
    log.t = ks * dt
    if layout.lyapunov and plan.lyapunov:
        log.lyapunov = table[:, layout.column("V")][:, 0]
    else:
        log.lyapunov[:] = math.nan
    if plan.truths is None:
        log.theta_true[:] = math.nan
    else:
        edges = np.searchsorted(log.t, _events(plan), side="left")
        bounds = [0, *(int(b) for b in edges), ks.size]
        for segment, truth in enumerate(plan.truths):
            log.theta_true[bounds[segment] : bounds[segment + 1]] = truth
    return table


def _events(plan: Plan) -> np.ndarray:
    """The payload events' times, from the truth block of ``plan.values``."""
    layout = plan.layout
    start = layout.n_values - layout.n_truth
    return plan.values[start : start + layout.segments - 1]
