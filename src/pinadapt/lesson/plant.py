"""The lesson's closed-form 2R plant in :math:`\\theta`-space, with a :math:`\\theta` schedule."""

from __future__ import annotations

from collections.abc import Sequence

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

    def true_parameters(self, t: float, parameterization: Parameterization) -> FloatArray | None:
        """:math:`\\theta(t)` when the controller adapts in the lesson's coordinates."""
        if isinstance(parameterization, LessonParameterization):
            return self.theta_at(t)
        return None
