r"""The momentum form's regressors, the inputs of the composite law's filters.

:math:`[Y_p \mid b_p]` with :math:`Y_p \theta + b_p = M(q)\dot q` and :math:`[Y_r \mid b_r]`
with :math:`Y_r \theta + b_r = g(q) - C^T(q, \dot q)\dot q` (known torques as a last column):
a parameterisation's exact ``momentum_regressors`` (Pinocchio's derivatives,
:mod:`pinadapt.model.momentum`) where it has them, else built from its regressor with a
central difference for :math:`\dot M \dot q`
(:class:`~pinadapt.control.adaptation.composite.Composite` explains their use).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..._validation import FloatArray

#: Time step [s] of the central difference that gives :math:`\dot M \dot q`'s regressor for a
#: parameterisation without ``momentum_regressors``.
_DIFFERENCE_STEP = 1e-6


def momentum_form(param: Any, q: FloatArray, qdot: FloatArray) -> tuple[FloatArray, FloatArray]:
    """:math:`[Y_p \\mid b_p]` and :math:`[Y_r \\mid b_r]` (known torques as a last column).

    :math:`Y_p \\theta + b_p = M(q) \\dot q` and :math:`Y_r \\theta + b_r = g - C^T \\dot q`:
    the parameterisation's exact ``momentum_regressors`` when it has them, else
    :func:`momentum_regressor` and :func:`rest_regressor`.
    """
    exact = getattr(param, "momentum_regressors", None)
    if exact is None:
        return momentum_regressor(param, q, qdot), rest_regressor(param, q, qdot)
    terms = exact(q, qdot)
    n = terms.momentum.shape[0]
    b_p = np.zeros(n) if terms.momentum_known is None else terms.momentum_known
    b_r = np.zeros(n) if terms.rest_known is None else terms.rest_known
    return np.column_stack((terms.momentum, b_p)), np.column_stack((terms.rest, b_r))


def _augmented(param: Any, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> Any:
    """:math:`[Y \\mid b]` at ``(q, qdot, v, a)``: regressor and known torque (zero if none)."""
    Y = np.asarray(param(q, qdot, v, a))
    known = getattr(param, "known_torque", None)
    b = known(q, qdot, v, a) if known is not None else np.zeros(Y.shape[0])
    return np.column_stack((Y, b))


def momentum_regressor(param: Any, q: FloatArray, qdot: FloatArray) -> FloatArray:
    """:math:`[Y_p \\mid b_p]` with :math:`Y_p \\theta + b_p = M(q) \\dot q`."""
    zero = np.zeros(qdot.shape)
    return np.asarray(
        _augmented(param, q, zero, zero, qdot) - _augmented(param, q, zero, zero, zero)
    )


def rest_regressor(param: Any, q: FloatArray, qdot: FloatArray) -> FloatArray:
    """:math:`[Y_r \\mid b_r]` with :math:`Y_r \\theta + b_r = g(q) - C^T(q, \\dot q) \\dot q`.

    :math:`C^T \\dot q = \\dot M \\dot q - C \\dot q`; :math:`\\dot M \\dot q` is the derivative
    of :math:`M(q) u` along :math:`\\dot q` at fixed :math:`u = \\dot q` (central difference,
    configurations moved on their manifold). The fallback for parameterisations without
    ``momentum_regressors``.
    """
    zero = np.zeros(qdot.shape)
    Y_g = _augmented(param, q, zero, zero, zero)
    Y_c = _augmented(param, q, qdot, qdot, zero) - Y_g
    h = _DIFFERENCE_STEP
    robot = getattr(param, "robot", None)
    if robot is not None and robot.nq != robot.nv:
        forward, backward = robot.integrate(q, h * qdot), robot.integrate(q, -h * qdot)
    else:
        forward, backward = q + h * qdot, q - h * qdot
    Y_mdot = (
        momentum_regressor(param, forward, qdot) - momentum_regressor(param, backward, qdot)
    ) / (2.0 * h)
    return np.asarray(Y_g - (Y_mdot - Y_c))
