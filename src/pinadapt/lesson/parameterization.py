"""The lesson's closed-form 5-column 2R regressor as a :class:`~pinadapt.Parameterization`."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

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

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`): the same closed form."""
        return ("lesson_regressor",), np.zeros(0), lambda P: _SymbolicLessonRegressor()


class _SymbolicLessonRegressor:
    """The lesson's regressor as CasADi expressions (compiled backend)."""

    def __call__(self, q: Any, qdot: Any, v: Any, a: Any) -> Any:
        import casadi as ca

        rows = lesson.regressor_entries(q, qdot, v, a, sin=ca.sin, cos=ca.cos)
        return ca.vertcat(*(ca.horzcat(*row) for row in rows))

    def error(self, q: Any, q_d: Any) -> Any:
        """:math:`q - q_d` (revolute joints)."""
        return q - q_d
