"""The lesson's desired motion."""

from __future__ import annotations

from .. import lesson
from ..control.trajectory import TrajectoryPoint


class LessonTrajectory:
    """The lesson's :math:`q_d = [0.6 \\sin 0.7t,\\ 0.5 \\cos 0.5t]` [rad]."""

    nv = 2

    def __call__(self, t: float) -> TrajectoryPoint:
        """Desired position, velocity and acceleration at ``t``."""
        return TrajectoryPoint(*lesson.desired_trajectory(t))
