"""Plants: the true arm the controller drives, whose inertias it never sees.

- :class:`PinocchioPlant`: forward dynamics (``pin.aba``) on its own copy of a robot, with
  physical payloads attached at given times.
- :class:`LessonPlant`: the lesson's closed-form 2R in :math:`\\theta`-space, with a
  :math:`\\theta` schedule, so that the lesson's (non-physical) payload step replays exactly.

True parameters are piecewise constant in time: a payload attached at :math:`t_p` is seen by
every dynamics evaluation at :math:`t \\ge t_p`, RK4 stages included (continuous time, as the
lesson's program).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..control.parameterization import Parameterization
from ..exceptions import PinadaptWarning
from ..model.payload import PayloadEvent
from ..model.robot import Robot


@runtime_checkable
class Plant(Protocol):
    """The true dynamics :math:`M \\ddot q + C \\dot q + g = \\tau`."""

    @property
    def nq(self) -> int:
        """Configuration size."""
        ...

    @property
    def nv(self) -> int:
        """Number of joints."""
        ...

    @property
    def event_times(self) -> tuple[float, ...]:
        """Times [s] at which the true parameters change."""
        ...

    def acceleration(
        self, t: float, q: FloatArray, qdot: FloatArray, tau: FloatArray
    ) -> FloatArray:
        """:math:`\\ddot q` at time ``t`` under torque ``tau``."""
        ...

    def integrate(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """Configuration reached from ``q`` by the displacement ``dq``."""
        ...

    def angles(self, q: FloatArray) -> FloatArray:
        """Joint coordinates (size ``nv``) of a configuration."""
        ...

    def mass_matrix(self, t: float, q: FloatArray) -> FloatArray:
        """The true :math:`M(q)` at time ``t``."""
        ...

    def kinetic_energy(self, t: float, q: FloatArray, v: FloatArray) -> float:
        """:math:`\\tfrac12 v^T M(q) v` of the true arm at time ``t``."""
        ...

    def true_parameters(self, t: float, parameterization: Parameterization) -> FloatArray | None:
        """The true parameters at ``t`` in ``parameterization``'s coordinates.

        ``None`` where they cannot be expressed there.
        """
        ...


class PinocchioPlant:
    """Forward dynamics of a Pinocchio robot, with payloads attached at given times.

    Args:
        robot: The true arm (its own inertias). A copy is made per payload segment.
        payloads: Payload events; each adds its rigid body to its link from its time on.
    """

    def __init__(self, robot: Robot, payloads: Sequence[PayloadEvent] = ()) -> None:
        events = sorted(payloads, key=lambda event: event.time)
        self.robot = robot
        self.events = tuple(events)
        self.nq, self.nv = robot.nq, robot.nv
        self._times = [-math.inf]
        self._robots = [robot]
        for event in events:
            self._times.append(event.time)
            self._robots.append(self._robots[-1].with_payload(event.payload))
        self._cache: dict[tuple[int, int], FloatArray | None] = {}
        # Own Data per segment: the dynamics calls below are the simulation's hot path.
        self._models = [r.model for r in self._robots]
        self._datas = [r.model.createData() for r in self._robots]

    @property
    def event_times(self) -> tuple[float, ...]:
        """Times [s] at which payloads attach."""
        return tuple(self._times[1:])

    def _segment(self, t: float) -> int:
        """Index of the payload segment in force at ``t``."""
        times = self._times
        for i in range(len(times) - 1, 0, -1):
            if t >= times[i]:
                return i
        return 0

    def robot_at(self, t: float) -> Robot:
        """The true robot (with the payloads attached by then) at time ``t``."""
        return self._robots[self._segment(t)]

    def acceleration(
        self, t: float, q: FloatArray, qdot: FloatArray, tau: FloatArray
    ) -> FloatArray:
        """:math:`\\ddot q` by the articulated-body algorithm (``pin.aba``)."""
        i = self._segment(t)
        try:
            return pin.aba(self._models[i], self._datas[i], q, qdot, tau)
        except (ValueError, RuntimeError, TypeError):
            self._robots[i].forward_dynamics(q, qdot, tau)  # raises DimensionError
            raise

    def integrate(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """``pin.integrate``: continuous joints stay on the unit circle."""
        return self.robot.integrate(q, dq)

    def angles(self, q: FloatArray) -> FloatArray:
        """Joint coordinates of a configuration."""
        return self.robot.angles(q) if self.nq != self.nv else np.array(q, dtype=float)

    def mass_matrix(self, t: float, q: FloatArray) -> FloatArray:
        """The true :math:`M(q)`."""
        return self.robot_at(t).mass_matrix(q)

    def kinetic_energy(self, t: float, q: FloatArray, v: FloatArray) -> float:
        """:math:`\\tfrac12 v^T M(q) v` (``pin.computeKineticEnergy``, one pass)."""
        i = self._segment(t)
        return float(pin.computeKineticEnergy(self._models[i], self._datas[i], q, v))

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`).

        The event times and each segment's standard parameters are runtime values, so one
        compiled loop serves every payload on an arm, and no payload (the segments are padded
        to :data:`~pinadapt.simulation.compiled.MIN_SEGMENTS` with events at :math:`+\\infty`):
        ``build(p)`` gives an object with ``acceleration`` (symbolic ABA), ``kinetic_energy``,
        ``integrate`` and ``angles``.
        """
        from ..model.symbolic import symbolic_arm
        from .compiled import MIN_SEGMENTS

        robots = list(self._robots)
        times = [float(t) for t in self._times[1:]]
        while len(robots) < MIN_SEGMENTS:  # a segment that never starts
            robots.append(robots[-1])
            times.append(math.inf)
        segments = len(robots)
        values = np.concatenate(
            [np.array(times, dtype=float)] + [r.standard_parameters().values for r in robots]
        )
        arm = symbolic_arm(self.robot)
        key = ("pinocchio_plant", arm.key(), segments)
        return key, values, lambda P: _SymbolicPlant(arm, P, segments)

    def true_parameters(self, t: float, parameterization: Parameterization) -> FloatArray | None:
        """The true robot's parameters in ``parameterization``'s coordinates (cached)."""
        robot = self.robot_at(t)
        key = (id(robot), id(parameterization))
        if key not in self._cache:
            self._cache[key] = _true_parameters(parameterization, robot)
        return self._cache[key]


class TruthWarning(PinadaptWarning):
    """A parameterisation that cannot give the true parameters: no θ_true and no V are logged."""


def _true_parameters(parameterization: Parameterization, robot: Robot) -> FloatArray | None:
    """``parameterization.true_parameters(robot)``, or ``None`` with one warning saying why."""
    name = type(parameterization).__name__
    method = getattr(parameterization, "true_parameters", None)
    if method is None:
        warnings.warn(
            f"{name} has no true_parameters(robot): the run logs no θ_true and no Lyapunov"
            " function",
            TruthWarning,
            stacklevel=4,
        )
        return None
    try:
        values = np.asarray(method(robot), dtype=float)
    except Exception as error:  # a user's method that fails: say so, keep running
        warnings.warn(
            f"{name}.true_parameters(robot) failed ({type(error).__name__}: {error}): the run"
            " logs no θ_true and no Lyapunov function",
            TruthWarning,
            stacklevel=4,
        )
        return None
    if values.shape != (len(parameterization.names),) or not np.all(np.isfinite(values)):
        warnings.warn(
            f"{name}.true_parameters(robot) returned shape {values.shape} or non-finite values"
            f" (expected {len(parameterization.names)} finite numbers): the run logs no θ_true"
            " and no Lyapunov function",
            TruthWarning,
            stacklevel=4,
        )
        return None
    return values


class _SymbolicPlant:
    """A :class:`PinocchioPlant` as CasADi expressions (compiled backend)."""

    def __init__(self, arm: Any, P: Any, segments: int) -> None:
        self.arm, self.P, self.segments = arm, P, segments

    def _parameters(self, t: Any) -> Any:
        """The segment's :math:`\\pi` in force at ``t`` (the last event with ``t >= time``)."""
        import casadi as ca

        events, size = self.segments - 1, 10 * self.arm.nb
        pi = self.P[events : events + size]
        for i in range(1, self.segments):
            start = events + i * size
            pi = ca.if_else(t >= self.P[i - 1], self.P[start : start + size], pi)
        return pi

    def acceleration(self, t: Any, q: Any, qdot: Any, tau: Any) -> Any:
        """Symbolic ``pin.aba`` with the true inertias at ``t``."""
        return self.arm.aba(q, qdot, tau, self._parameters(t))

    def kinetic_energy(self, t: Any, q: Any, v: Any) -> Any:
        """Symbolic ``pin.computeKineticEnergy`` with the true inertias at ``t``."""
        return self.arm.kinetic_energy(q, v, self._parameters(t))

    def integrate(self, q: Any, dq: Any) -> Any:
        """Symbolic ``pin.integrate``."""
        return self.arm.integrate(q, dq)

    def angles(self, q: Any) -> Any:
        """Joint coordinates of a configuration."""
        return self.arm.angles(q)
