r"""The compiled backend of :func:`~pinadapt.simulation.loop.simulate`: the same loop, in C.

The loop the Python path runs is run again by the engine of
:mod:`pinadapt.control.compiled` (the controller, the laws, the deployable controller's step)
with ``loop.c`` (RK4, the sampled loop's sensors and held torque, statistics, logged rows,
divergence), on the components' generated functions:

- continuous control: the controller in every RK4 stage, ``x = [q, qdot, theta_hat, z]``,
  the box, the law's constraint and its estimate restored after each step;
- sampled control: the deployable controller — the same C as
  ``DigitalController(backend="compiled")`` and the C export — at its instants, on the
  sensors' readings (the noise drawn from the sensors' own generator, the encoder's rounding
  done in C), its torque held while RK4 integrates the plant.

Each part is compiled once per structure and cached (:mod:`pinadapt.codegen`): the trajectory,
the regressor (and its momentum form for the composite law), the plant, and the engine (once
for every run). Gains, the law, its options and modifications, bounds, limits, the sampling,
the payloads and ``dt`` are runtime values: none of them compiles anything. Results equal the
Python path's to round-off.

``symbolic()`` (see :mod:`pinadapt.control.compiled`) raises ``NotImplementedError(reason)``
for a configuration it cannot express; ``backend="auto"`` then runs the Python path and says
why. Not compiled: a plant that integrates itself (:class:`~pinadapt.MujocoPlant`), the
composite law on a parameterisation without exact momentum regressors
(:class:`~pinadapt.ArmatureParameterization`), and components without a ``symbolic()``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ...codegen import CompileError
from .build import MIN_SEGMENTS

__all__ = ["CHUNK", "MIN_SEGMENTS", "CompileError", "Plan", "compile_plan", "prepare", "run"]

#: The engine's codes of a law's solve that failed on a blown-up state (``engine.h``:
#: ``PA_E_SINGULAR``, ``PA_E_INERTIA``): the run diverged, as the Python loop reports it.
_BLOWN = (-3, -4)
#: Steps per call into the compiled loop (Ctrl-C, progress and logging happen between).
CHUNK = 2048


class Plan:
    """A loop ready to compile: its parts, layout, display name and runtime values."""

    def __init__(self, **fields: Any) -> None:
        self.parts = fields["parts"]
        self.groups: list[Any] = fields["groups"]
        self.layout = fields["layout"]
        self.name: str = fields["name"]
        self.values: np.ndarray = fields["values"]
        self.ints: dict[str, int] = fields["ints"]
        self.truths: list[np.ndarray] | None = fields["truths"]
        self.truth = fields["truth"]
        self.segments: int = fields["segments"]
        self.lyapunov: bool = fields["lyapunov"]
        self.sampled = fields["sampled"]
        self.library: Any = None
        self.functions: dict[str, Any] = {}


def prepare(
    plant: Any,
    controller: Any,
    trajectory: Any,
    *,
    dt: float,
    lyapunov: bool,
    control: Any = None,
) -> tuple[Plan | None, str | None]:
    """``(plan, None)`` when this backend covers the run, else ``(None, reason)``.

    ``control`` is the loop's control component (continuous or sampled).
    """
    try:
        import casadi  # noqa: F401
    except ImportError:
        return None, "casadi is not installed (pip install casadi)"
    from ...codegen import CompilerMissingError, compiler
    from ...control.compiled import controller_parts, not_compiled
    from .build import Layout, plant_functions, stage_functions, truth_block

    try:
        compiler()
    except CompilerMissingError as error:
        return None, str(error)
    sampling = getattr(getattr(control, "digital", None), "sampling", None)
    if sampling is not None and getattr(plant, "step", None) is not None:
        return (
            None,
            f"the plant {type(plant).__name__} integrates itself (its step is not compiled)",
        )
    reason = not_compiled("plant", plant)
    if reason is not None:
        return None, reason
    try:
        parts = controller_parts(controller, trajectory, sampling, products=sampling is not None)
        group, plant_values = plant_functions(plant, parts.nq, parts.nv, accel=sampling is not None)
        groups = [*parts.groups, group]
        if sampling is None:
            groups.append(
                stage_functions(plant, controller, parts.ints, parts.nq, parts.nv, parts.p)
            )
    except NotImplementedError as error:
        return None, str(error)
    ints = dict(parts.ints)
    ints["OFF_PLANT"] = parts.values.add("plant", plant_values)
    truth, truths, segments = truth_block(plant, controller.parameterization, parts.law)
    measured = bool(getattr(control, "measuring", False))
    layout = Layout(parts.nq, parts.nv, parts.p, parts.law.state_size, measured)
    robot = getattr(plant, "robot", None)
    plan = Plan(
        parts=parts, groups=groups, layout=layout,
        name=robot.name if robot is not None else type(plant).__name__,
        values=parts.values.array(), ints=ints, truths=truths, truth=truth, segments=segments,
        lyapunov=lyapunov, sampled=sampling,
    )  # fmt: skip
    return plan, None


def compile_plan(plan: Plan, status: Callable[[str], None] | None) -> float | None:
    """Load ``plan``'s libraries, compiling what no cache holds.

    Returns:
        The seconds spent generating and compiling, ``None`` when everything was loaded
        (from this process or the cache).

    Raises:
        CompileError: Something could not be compiled or loaded.
    """
    from ... import codegen
    from ...control.compiled import engine_request, load_parts

    engine = engine_request([codegen.source(__file__, "loop.c")], kind="loop")
    plan.functions, plan.library, seconds = load_parts(plan.groups, engine, status)
    return seconds


def _loop_ints(plan: Plan, control: Any, dt: float, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """The loop's integers and doubles (``loop.c``): ``limit`` the divergence bound."""
    layout = plan.layout
    sensors = getattr(control, "sensors", None)
    noise = sensors is not None and sensors.position_noise > 0.0
    quantized = sensors is not None and sensors.resolution is not None
    li = [
        1 if plan.sampled is not None else 0,
        getattr(control, "every", 1),
        int(layout.measured),
        int(noise),
        int(quantized),
        plan.segments,
        plan.parts.law.n_extras,
        int(plan.lyapunov),
        int(plan.truths is not None),
        layout.nrow,
    ]
    ld = [
        dt,
        limit * limit,
        float(getattr(sensors, "position_noise", 0.0)) if noise else 0.0,
        float(getattr(sensors, "resolution", 1.0)) if quantized else 1.0,
    ]
    return np.array(li, dtype=np.int64), np.array(ld, dtype=float)


# The loop's parts (plan, record, plant, controller) and its options, as the Python loop's.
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
    control: Any = None,
) -> None:
    """Run the loop, feeding ``state`` (the Python path's run record: log, stats, x, step).

    The compiled loop writes the logged rows straight into one table whose columns become the
    log's arrays, and keeps the statistics itself; between chunks of :data:`CHUNK` steps this
    function only updates the run record (so Ctrl-C and a divergence leave it consistent).

    Raises:
        DivergedError: As the Python loop, at the same step.
        PinadaptError: The compiled step failed.
    """
    if plan.library is None:
        compile_plan(plan, status)
    runner = _Runner(plan, state, control, steps=steps, dt=dt, log_every=log_every, limit=limit)
    k = 0
    while k <= steps:
        k = runner.chunk(k)
        if progress is not None and k <= steps:
            progress(k, steps)
    if progress is not None:
        progress(steps, steps)


class _Runner:
    """One compiled run: the engine's context, the buffers, one chunk at a time."""

    def __init__(
        self, plan: Plan, state: Any, control: Any, *, steps: int, dt: float, log_every: int,
        limit: float,
    ) -> None:  # fmt: skip
        from ...control.compiled import Engine

        self.plan, self.state, self.control = plan, state, control
        self.steps, self.dt, self.every = steps, dt, log_every
        law = plan.parts.law
        prior = law.prior if law.prior is not None else np.zeros(plan.layout.p)
        self.engine = Engine(plan.library, plan.ints, plan.functions, plan.values, prior)
        self.li, self.ld = _loop_ints(plan, control, dt, limit)
        self.truth = np.ascontiguousarray(plan.truth if plan.truth.size else np.zeros(1))
        self.x = np.array(state.x, dtype=float)
        n, p, nz = plan.layout.nv, plan.layout.p, plan.layout.nz
        self.row = np.zeros(plan.layout.nrow)
        self.stats = np.zeros(4 * n + 4)
        self.blown = np.zeros(p)
        self.held = np.zeros(n + p + nz + n + 1 + 2 * n)
        self.digital = self._digital(control) if plan.sampled is not None else np.zeros(1)
        self.table = _log_table(state.log, plan, steps=steps, dt=dt, log_every=log_every)
        self.event_k = _first_step_at(state.stats.event, dt, steps)
        self.draws = np.zeros(1)
        self._function = _entry(plan.library)

    def _digital(self, control: Any) -> np.ndarray:
        """The deployable controller's memory, reset to its initial estimate."""
        import ctypes

        library, ctx = self.plan.library, self.engine.ctx
        at = library.pinadapt_digital_at
        at.restype = ctypes.c_longlong
        at.argtypes = [ctypes.c_void_p, ctypes.c_int]
        size = int(at(ctypes.byref(ctx), 16))
        memory = np.zeros(size)
        prior_at = int(at(ctypes.byref(ctx), 15))
        law = self.plan.parts.law
        if law.prior is not None:
            memory[prior_at : prior_at + self.plan.layout.p] = law.prior
        else:
            memory[4] = 1.0  # the leakage's prior: the first state's estimate
        self.engine.point_prior_at(memory[prior_at:])
        theta0 = np.ascontiguousarray(control.digital._theta0, dtype=float)
        reset = library.pinadapt_digital_reset
        reset.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
        reset(ctypes.byref(ctx), memory.ctypes.data, theta0.ctypes.data)
        self._prior_at = prior_at
        return memory

    def _draws(self, k: int, count: int) -> None:
        """The standard normal draws of the control instants in steps ``k … k + count - 1``."""
        if not self.li[3]:
            return
        every = int(self.li[1])
        first = -(-k // every) * every
        instants = len(range(first, k + count, every))
        n = self.plan.layout.nv
        if instants > 0:
            rng = self.control.sensors._rng
            self.draws = np.ascontiguousarray(rng.standard_normal((instants, n)))

    def chunk(self, k: int) -> int:
        """Run up to :data:`CHUNK` steps from ``k``; the next step to run."""
        import ctypes

        from ...exceptions import PinadaptError
        from ..records import DivergedError, blown

        plan, state, steps, dt = self.plan, self.state, self.steps, self.dt
        layout = plan.layout
        nq, n = layout.nq, layout.nv
        count = min(CHUNK, steps + 1 - k)
        self._draws(k, count)
        steps_done = ctypes.c_longlong(0)
        code = self._function(
            ctypes.byref(self.engine.ctx), _ptr(self.li), _ptr(self.ld), _ptr(self.truth),
            _ptr(self.x), _ptr(self.digital), _ptr(self.draws), _ptr(self.held), k, count,
            steps, self.every, self.event_k, _ptr(self.table), _ptr(self.row), _ptr(self.stats),
            _ptr(self.blown), ctypes.byref(steps_done),
        )  # fmt: skip
        done = int(steps_done.value)
        if code < 0 and code not in _BLOWN:
            raise PinadaptError(f"the compiled step failed at step {k + done} (code {code})")
        last = k + done - 1  # the last step counted
        self._statistics()
        state.log.size = _logged(last, self.every, steps)
        if code in _BLOWN:  # the law's solve failed on a state that blew up: a divergence
            state.step, state.time = k + done, (k + done) * dt
            state.x = self.x.copy()
            name, values = blown(state.x, nq, n)
            raise DivergedError((k + done) * dt, "law" if name == "state" else name, values)
        if code in (1, 3):  # this step's torque or estimate diverged: that step is not counted
            state.step, state.time = k + done, (k + done) * dt
            state.x = self.x.copy()
            if code == 1:
                raise DivergedError((k + done) * dt, "tau", self.row[layout.column("tau")].copy())
            raise DivergedError((k + done) * dt, "theta_hat", self.blown.copy())
        state.x = self.x.copy()
        if code == 2:
            state.step, state.time = last + 1, last * dt
            raise DivergedError(last * dt + dt, *blown(state.x, nq, n))
        state.step, state.time = (last if last == steps else last + 1), last * dt
        return k + done

    def _statistics(self) -> None:
        """Copy the C statistics into the run record and the control's counters."""
        stats, n = self.state.stats, self.plan.layout.nv
        acc = self.stats
        stats.sq_before[:], stats.sq_after[:] = acc[:n], acc[n : 2 * n]
        stats.peak_tau[:] = acc[2 * n : 3 * n]
        stats.count_before, stats.count_after = int(acc[3 * n]), int(acc[3 * n + 1])
        control = self.control
        if control is None:
            return
        control.saturated = int(acc[3 * n + 2])
        if self.plan.sampled is not None:
            control.samples = int(acc[3 * n + 3])
            control.noise_sq = acc[3 * n + 4 :].copy()
            law = control.controller.law
            if getattr(law, "prior", 0) is None and self.digital[4] == 0.0:
                prior = self.digital[self._prior_at : self._prior_at + self.plan.layout.p]
                law.prior = prior.copy()  # as the Python loop's first step sets it


def _entry(library: Any) -> Any:
    import ctypes

    function = library.pinadapt_run
    if getattr(function, "_pinadapt_typed", False):
        return function
    p, long = ctypes.c_void_p, ctypes.c_longlong
    function.restype = ctypes.c_int
    function.argtypes = [p, p, p, p, p, p, p, p, long, long, long, long, long, p, p, p, p, p]
    function._pinadapt_typed = True
    return function


def _ptr(array: np.ndarray) -> int:
    return int(array.ctypes.data)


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
    if layout.measured:
        log.q_measured = table[:, layout.column("q_measured")]
        log.qdot_measured = table[:, layout.column("qdot_measured")]
    log.t = ks * dt
    log.lyapunov = table[:, layout.column("V")][:, 0]
    if plan.truths is None:
        log.theta_true[:] = math.nan
    else:
        events = plan.truth[: plan.segments - 1]
        edges = np.searchsorted(log.t, events, side="left")
        bounds = [0, *(int(b) for b in edges), ks.size]
        for segment, truth in enumerate(plan.truths):
            log.theta_true[bounds[segment] : bounds[segment + 1]] = truth
    return table
