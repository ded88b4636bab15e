"""The lesson's closed-form 5-column 2R regressor as a :class:`~pinadapt.Parameterization`."""

from __future__ import annotations

from .. import lesson
from .._validation import FloatArray
from ..model.robot import Robot


class LessonParameterization:
    """The lesson's closed-form 2R regressor in :math:`\\theta = [\\theta_1 \\dots \\theta_5]`."""

    names = lesson.PARAMETER_NAMES
    #: θ1..θ3 are inertias, θ4 and θ5 gravity torques (they include g).
    units = ("kg·m²", "kg·m²", "kg·m²", "N·m", "N·m")
    nq = 2
    nv = 2

    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """The lesson's 2 x 5 :math:`Y`."""
        return lesson.regressor(q, qdot, v, a)

    def true_parameters(self, robot: Robot) -> FloatArray:
        """:math:`\\theta = L \\pi` of a planar 2R ``robot`` (see :func:`lesson.parameter_map`)."""
        return lesson.parameter_map(robot) @ robot.standard_parameters().values
