"""The lesson's closed-form 5-column 2R regressor as a :class:`~pinadapt.Parameterization`."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .. import lesson
from .._validation import FloatArray
from ..control.parameterization import MomentumRegressors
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

    def momentum_regressors(self, q: FloatArray, qdot: FloatArray) -> MomentumRegressors:
        """The closed forms of :math:`M \\dot q` and :math:`g - C^T \\dot q` in :math:`\\theta`.

        :math:`T = \\tfrac12 \\dot q^T M \\dot q` depends on :math:`q` through
        :math:`c_2` only, so :math:`C^T \\dot q = \\partial T / \\partial q =
        (0,\\ -\\theta_2 s_2 \\dot q_1 (\\dot q_1 + \\dot q_2))`.
        """
        c2, s2 = np.cos(q[1]), np.sin(q[1])
        c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
        v1, v2 = qdot
        momentum = np.array(
            [[v1, c2 * (2.0 * v1 + v2), v2, 0.0, 0.0], [0.0, c2 * v1, v1 + v2, 0.0, 0.0]]
        )
        rest = np.array([[0.0, 0.0, 0.0, c1, c12], [0.0, s2 * v1 * (v1 + v2), 0.0, 0.0, c12]])
        return MomentumRegressors(momentum, rest)

    def true_parameters(self, robot: Robot) -> FloatArray:
        """:math:`\\theta = L \\pi` of a planar 2R ``robot`` (see :func:`lesson.parameter_map`)."""
        return lesson.parameter_map(robot) @ robot.standard_parameters().values

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`): the same closed form."""
        return ("lesson_regressor",), np.zeros(0), lambda P: _SymbolicLessonRegressor()


class _SymbolicLessonRegressor:
    """The lesson's regressor as CasADi expressions (compiled forms)."""

    continuous = False

    def __call__(self, q: Any, qdot: Any, v: Any, a: Any) -> Any:
        import casadi as ca

        rows = lesson.regressor_entries(q, qdot, v, a, sin=ca.sin, cos=ca.cos)
        return ca.vertcat(*(ca.horzcat(*row) for row in rows))

    def momentum(self, q: Any, qdot: Any) -> tuple[Any, Any]:
        """:meth:`LessonParameterization.momentum_regressors`' closed forms, a zero known column."""
        import casadi as ca

        c2, s2 = ca.cos(q[1]), ca.sin(q[1])
        c1, c12 = ca.cos(q[0]), ca.cos(q[0] + q[1])
        v1, v2 = qdot[0], qdot[1]
        momentum = [
            [v1, c2 * (2.0 * v1 + v2), v2, 0.0, 0.0, 0.0],
            [0.0, c2 * v1, v1 + v2, 0.0, 0.0, 0.0],
        ]
        rest = [[0.0, 0.0, 0.0, c1, c12, 0.0], [0.0, s2 * v1 * (v1 + v2), 0.0, 0.0, c12, 0.0]]
        return (
            ca.vertcat(*(ca.horzcat(*row) for row in momentum)),
            ca.vertcat(*(ca.horzcat(*row) for row in rest)),
        )

    def error(self, q: Any, q_d: Any) -> Any:
        """:math:`q - q_d` (revolute joints)."""
        return q - q_d
