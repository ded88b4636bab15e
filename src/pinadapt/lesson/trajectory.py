"""The lesson's desired motion."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .. import lesson
from .._validation import FloatArray
from ..control.trajectory import TrajectoryPoint


class LessonTrajectory:
    """The lesson's :math:`q_d = [0.6 \\sin 0.7t,\\ 0.5 \\cos 0.5t]` [rad]."""

    nv = 2

    def __call__(self, t: float) -> TrajectoryPoint:
        """Desired position, velocity and acceleration at ``t``."""
        return TrajectoryPoint(*lesson.desired_trajectory(t))

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`): the same closed form."""

        def build(P: Any) -> Callable[[Any], Any]:
            import casadi as ca

            def desired(t: Any) -> Any:
                parts = lesson.desired_trajectory(t, sin=ca.sin, cos=ca.cos)
                return tuple(ca.vertcat(*part) for part in parts)

            return desired

        return ("lesson_trajectory",), np.zeros(0), build
