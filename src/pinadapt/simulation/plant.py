"""Plants: the true arm the controller drives, whose inertias it never sees.

- :class:`PinocchioPlant`: forward dynamics (``pin.aba``) on its own copy of a robot, with
  physical payloads attached at given times, the joints' armature and viscous damping.
- :class:`LessonPlant`: the lesson's closed-form 2R in :math:`\\theta`-space, with a
  :math:`\\theta` schedule, so that the lesson's (non-physical) payload step replays exactly.

True parameters are piecewise constant in time: a payload attached at :math:`t_p` is seen by
every dynamics evaluation at :math:`t \\ge t_p`, RK4 stages included (continuous time, as the
lesson's program).
"""

from __future__ import annotations

import bisect
import functools
import math
import warnings
from collections.abc import Callable, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray
from ..control.friction import FrictionParameterization, as_friction
from ..control.parameterization import Parameterization
from ..exceptions import PinadaptWarning
from ..model.matching import same_bodies
from ..model.payload import PayloadEvent
from ..model.robot import Robot


@runtime_checkable
class Plant(Protocol):
    """The true dynamics :math:`M \\ddot q + C \\dot q + g = \\tau`.

    A plant with its own integrator also offers ``step(t, q, qdot, tau, dt) -> (q_next,
    qdot_next)``, one step of it under a torque held over the step
    (:class:`~pinadapt.simulation.mujoco_plant.MujocoPlant`); a wrapper that changes the
    dynamics (:class:`~pinadapt.FrictionPlant`) does not pass it on.
    """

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
    r"""Forward dynamics of a Pinocchio robot, with payloads attached at given times.

    The arm is the one MuJoCo simulates from the same file:

    .. math:: (M(q) + \mathrm{diag}(a))\,\ddot q + C(q, \dot q)\,\dot q + g(q)
       = \tau - D \dot q,

    with the robot's armature :math:`a` (``robot.armature``; ``pin.aba``, ``pin.crba`` and the
    kinetic energy include it, so :meth:`mass_matrix` and :meth:`kinetic_energy` do) and its
    viscous joint damping :math:`D` (``robot.damping``, applied here: Pinocchio's algorithms
    do not), MuJoCo's passive ``-damping · qvel``. MuJoCo's friction loss (a dry-friction
    constraint of its solver) is not applied (``robot.friction_loss`` says whether the file
    has one; :class:`~pinadapt.FrictionPlant` adds a smoothed Coulomb friction).

    Args:
        robot: The true arm (its own inertias). A copy is made per payload segment.
        payloads: Payload events; each adds its rigid body to its link from its time on.
        damping: :math:`D` [N·m·s/rad, N·s/m], >= 0, one value or one per joint; default the
            robot's (a URDF's ``<dynamics damping>``, an MJCF's ``damping``); 0 for none.
    """

    def __init__(
        self,
        robot: Robot,
        payloads: Sequence[PayloadEvent] = (),
        *,
        damping: ArrayLike | None = None,
    ) -> None:
        events = sorted(payloads, key=lambda event: event.time)
        self.robot = robot
        self.events = tuple(events)
        self.nq, self.nv = robot.nq, robot.nv
        self.damping = (
            robot.damping if damping is None else as_friction(damping, self.nv, "damping")
        )
        self._damped = bool(np.any(self.damping))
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
        return segment_at(self._times, t)

    def robot_at(self, t: float) -> Robot:
        """The true robot (with the payloads attached by then) at time ``t``."""
        return self._robots[self._segment(t)]

    @property
    def armature(self) -> FloatArray:
        """The joints' armature [kg·m², kg] (the robot's; part of :math:`M`)."""
        return self.robot.armature

    def acceleration(
        self, t: float, q: FloatArray, qdot: FloatArray, tau: FloatArray
    ) -> FloatArray:
        """:math:`\\ddot q` by the articulated-body algorithm (``pin.aba``), damping applied."""
        i = self._segment(t)
        if self._damped:
            tau = tau - self.damping * qdot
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
        """The true :math:`M(q)`, armature included."""
        return self.robot_at(t).mass_matrix(q)

    def kinetic_energy(self, t: float, q: FloatArray, v: FloatArray) -> float:
        """:math:`\\tfrac12 v^T M(q) v`, armature included (``pin.computeKineticEnergy``)."""
        i = self._segment(t)
        return float(pin.computeKineticEnergy(self._models[i], self._datas[i], q, v))

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`).

        The event times, each segment's standard parameters, the armature and the damping
        are runtime values, so one compiled loop serves every payload on an arm, and no
        payload (the segments are padded to :data:`~pinadapt.simulation.compiled.MIN_SEGMENTS`
        with events at :math:`+\\infty`): ``build(p)`` gives an object with ``acceleration``
        (symbolic ABA, armature and damping included), ``kinetic_energy`` (armature
        included), ``integrate`` and ``angles``.
        """
        from ..model.symbolic import symbolic_arm
        from .compiled.build import pad_segments

        robots, times = pad_segments(self._robots, [float(t) for t in self._times[1:]])
        segments = len(robots)
        values = np.concatenate(
            [np.array(times, dtype=float)]
            + [r.standard_parameters().values for r in robots]
            + [self.armature, self.damping]
        )
        arm = symbolic_arm(self.robot)
        key = ("pinocchio_plant", arm.key(), segments, self._damped)
        return key, values, lambda P: _SymbolicPlant(arm, P, segments, self._damped)

    def true_parameters(self, t: float, parameterization: Parameterization) -> FloatArray | None:
        """The true robot's parameters in ``parameterization``'s coordinates (cached).

        ``None`` (with a :class:`TruthWarning`) where the parameterisation's robot has other
        bodies than the plant's (another tree, joint frames or axes: see
        :func:`pinadapt.model.matching.same_bodies`). A friction parameterisation's viscous
        friction is the plant's damping.
        """
        robot = self.robot_at(t)
        key = (id(robot), id(parameterization))
        if key not in self._cache:
            friction = None
            if isinstance(parameterization, FrictionParameterization):
                friction = (self.damping, np.zeros(self.nv))
            self._cache[key] = true_parameters_or_none(parameterization, robot, friction)
        return self._cache[key]


class TruthWarning(PinadaptWarning):
    """A parameterisation that cannot give the true parameters: no θ_true and no V are logged."""


def segment_at(times: Sequence[float], t: float) -> int:
    """Index of the payload segment in force at ``t``: the last ``times[i] <= t`` (0 before all).

    ``times[0]`` is the run's start; segment ``i`` begins when the ``i``-th payload attaches.
    """
    return max(0, bisect.bisect_right(times, t, lo=1) - 1)


def true_parameters_or_none(
    parameterization: Parameterization, robot: Robot, friction: Any = None
) -> FloatArray | None:
    """``parameterization.true_parameters(robot)``, or ``None`` with one warning saying why."""
    name = type(parameterization).__name__
    method = getattr(parameterization, "true_parameters", None)
    model = getattr(parameterization, "robot", None)
    if isinstance(model, Robot) and model is not robot and not same_bodies(model, robot):
        warnings.warn(
            "the plant's bodies are not the model's (other joint frames, axes or tree): the"
            " run logs no θ_true and no Lyapunov function",
            TruthWarning,
            stacklevel=4,
        )
        return None
    if friction is not None and method is not None:
        method = functools.partial(method, friction=friction)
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
    """A :class:`PinocchioPlant` as CasADi expressions (compiled backend).

    ``P`` is ``[event times, π of each segment, armature, damping]``.
    """

    def __init__(self, arm: Any, P: Any, segments: int, damped: bool) -> None:
        self.arm, self.P, self.segments, self.damped = arm, P, segments, damped
        start = segments - 1 + segments * 10 * arm.nb
        self.armature = P[start : start + arm.nv]
        self.damping = P[start + arm.nv : start + 2 * arm.nv]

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
        """Symbolic ``pin.aba`` with the true inertias at ``t``, armature and damping."""
        if self.damped:
            tau = tau - self.damping * qdot
        return self.arm.aba(q, qdot, tau, self._parameters(t), self.armature)

    def kinetic_energy(self, t: Any, q: Any, v: Any) -> Any:
        """Symbolic ``pin.computeKineticEnergy`` with the true inertias at ``t`` and armature."""
        return self.arm.kinetic_energy(q, v, self._parameters(t), self.armature)

    def integrate(self, q: Any, dq: Any) -> Any:
        """Symbolic ``pin.integrate``."""
        return self.arm.integrate(q, dq)

    def angles(self, q: Any) -> Any:
        """Joint coordinates of a configuration."""
        return self.arm.angles(q)

    def configuration(self, angles: Any) -> Any:
        """The configuration of joint coordinates."""
        return self.arm.configuration(angles)
