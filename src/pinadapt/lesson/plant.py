"""The lesson's closed-form 2R plant in :math:`\\theta`-space, with a :math:`\\theta` schedule."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import lesson
from .._validation import FloatArray, as_finite_float, as_vector
from ..control.parameterization import Parameterization
from .parameterization import LessonParameterization


class LessonPlant:
    """The lesson's closed-form 2R plant in :math:`\\theta`-space.

    Args:
        theta: True parameters before any event (default the lesson's nominal).
        steps: ``(time, delta)`` pairs: from ``time`` on, ``delta`` is added to :math:`\\theta`
            (default: the lesson's step at 3 s; pass ``()`` for none).
    """

    nq = 2
    nv = 2

    def __init__(
        self,
        theta: ArrayLike = lesson.THETA_NOMINAL,
        steps: Sequence[tuple[float, ArrayLike]] = ((lesson.PAYLOAD_TIME, lesson.THETA_STEP),),
    ) -> None:
        self.theta = as_vector("theta", theta, 5)
        self.steps = tuple(
            (as_finite_float("step time", time), as_vector("step", delta, 5))
            for time, delta in sorted(steps, key=lambda step: step[0])
        )
        values = [self.theta]
        for _, delta in self.steps:
            values.append(values[-1] + delta)
        self._values = values

    @property
    def event_times(self) -> tuple[float, ...]:
        """Times [s] at which :math:`\\theta` steps."""
        return tuple(time for time, _ in self.steps)

    def theta_at(self, t: float) -> FloatArray:
        """True :math:`\\theta(t)`."""
        index = 0
        for i, (time, _) in enumerate(self.steps):
            if t >= time:
                index = i + 1
        return self._values[index]

    def acceleration(
        self, t: float, q: FloatArray, qdot: FloatArray, tau: FloatArray
    ) -> FloatArray:
        """:math:`\\ddot q = M^{-1}(\\tau - C \\dot q - g)` of the closed form."""
        theta = self.theta_at(t)
        rhs = tau - lesson.coriolis_matrix(q, qdot, theta) @ qdot - lesson.gravity_vector(q, theta)
        return np.asarray(np.linalg.solve(lesson.mass_matrix(q, theta), rhs), dtype=np.float64)

    def integrate(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """Plain addition (both joints are revolute)."""
        return q + dq

    def angles(self, q: FloatArray) -> FloatArray:
        """The configuration is the joint coordinates."""
        return np.array(q, dtype=float)

    def mass_matrix(self, t: float, q: FloatArray) -> FloatArray:
        """The true :math:`M(q)`."""
        return lesson.mass_matrix(q, self.theta_at(t))

    def kinetic_energy(self, t: float, q: FloatArray, v: FloatArray) -> float:
        """:math:`\\tfrac12 v^T M(q) v` of the closed form."""
        return 0.5 * float(v @ self.mass_matrix(t, q) @ v)

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`).

        The step times and the θ of each segment are runtime values (padded to
        :data:`~pinadapt.simulation.compiled.MIN_SEGMENTS` segments with steps at
        :math:`+\\infty`); the dynamics are the closed forms of :mod:`pinadapt.lesson`, solved
        for :math:`\\ddot q` by Cramer's rule.
        """
        from ..simulation.compiled.build import pad_segments

        thetas, times = pad_segments(self._values, [float(t) for t in self.event_times])
        segments = len(thetas)
        values = np.concatenate([np.array(times, dtype=float), *thetas])
        return ("lesson_plant", segments), values, lambda P: _SymbolicLessonPlant(P, segments)

    def true_parameters(self, t: float, parameterization: Parameterization) -> FloatArray | None:
        """:math:`\\theta(t)` when the controller adapts in the lesson's coordinates."""
        if isinstance(parameterization, LessonParameterization):
            return self.theta_at(t)
        return None


class _SymbolicLessonPlant:
    """The lesson's plant as CasADi expressions (compiled backend)."""

    def __init__(self, P: Any, segments: int) -> None:
        self.P, self.segments = P, segments

    def _theta(self, t: Any) -> Any:
        import casadi as ca

        events = self.segments - 1
        theta = self.P[events : events + 5]
        for i in range(1, self.segments):
            start = events + 5 * i
            theta = ca.if_else(t >= self.P[i - 1], self.P[start : start + 5], theta)
        return theta

    def acceleration(self, t: Any, q: Any, qdot: Any, tau: Any) -> Any:
        """:math:`M^{-1}(\\tau - C \\dot q - g)` of the closed form."""
        import casadi as ca

        theta = self._theta(t)
        (m11, m12), (_, m22) = lesson.mass_entries(q, theta, cos=ca.cos)
        C = lesson.coriolis_entries(q, qdot, theta, sin=ca.sin)
        g = lesson.gravity_entries(q, theta, cos=ca.cos)
        b1 = tau[0] - (C[0][0] * qdot[0] + C[0][1] * qdot[1]) - g[0]
        b2 = tau[1] - (C[1][0] * qdot[0] + C[1][1] * qdot[1]) - g[1]
        det = m11 * m22 - m12 * m12
        return ca.vertcat((m22 * b1 - m12 * b2) / det, (m11 * b2 - m12 * b1) / det)

    def kinetic_energy(self, t: Any, q: Any, v: Any) -> Any:
        """:math:`\\tfrac12 v^T M v` of the closed form."""
        (m11, m12), (_, m22) = self._mass(t, q)
        return 0.5 * (v[0] * (m11 * v[0] + m12 * v[1]) + v[1] * (m12 * v[0] + m22 * v[1]))

    def _mass(self, t: Any, q: Any) -> Any:
        import casadi as ca

        return lesson.mass_entries(q, self._theta(t), cos=ca.cos)

    def integrate(self, q: Any, dq: Any) -> Any:
        """Plain addition (both joints are revolute)."""
        return q + dq

    def angles(self, q: Any) -> Any:
        """The configuration is the joint coordinates."""
        return q
