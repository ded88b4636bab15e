r"""The gradient law of Slotine and Li.

.. math:: \dot{\hat\theta} = -\Gamma\, Y^T(q, \dot q, \dot q_r, \ddot q_r)\, s,
   \qquad V_\theta = \tfrac12 \tilde\theta^T \Gamma^{-1} \tilde\theta,

so that with :math:`V = \tfrac12 s^T M s + V_\theta`, :math:`\dot V = -s^T K_D s \le 0`
(J.-J. E. Slotine and W. Li, "On the adaptive control of robot manipulators", Int. J. Robotics
Research 6(3), 1987). The controller's box projection keeps this inequality (P. A. Ioannou
and J. Sun, *Robust Adaptive Control*, 1996, §4.4).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from ..._validation import FloatArray, as_spd_matrix
from ...exceptions import DimensionError
from .base import NO_STATE, AdaptationLaw, LawInput


class Gradient(AdaptationLaw):
    """:math:`\\dot{\\hat\\theta} = -\\Gamma Y^T s` (the default law).

    Args:
        Gamma: :math:`\\Gamma`, symmetric positive definite: a scalar, a diagonal or a matrix.
            A scalar or vector is expanded to the parameterisation's size when the controller
            binds the law.
    """

    name: ClassVar[str] = "gradient"
    options: ClassVar[tuple[str, ...]] = ("Gamma",)

    def __init__(self, Gamma: ArrayLike) -> None:
        self._given = Gamma
        array = np.asarray(Gamma, dtype=float)
        self.Gamma: FloatArray = np.zeros((0, 0))
        if array.ndim == 2 or array.ndim == 1:
            self._set(as_spd_matrix("Gamma", array, array.shape[0]))
        else:
            as_spd_matrix("Gamma", array, 1)  # checks the scalar now; sized by bind()

    def _set(self, Gamma: FloatArray) -> None:
        self.Gamma = Gamma
        self.Gamma_inv = np.linalg.inv(Gamma)
        diagonal = np.diag(Gamma).copy()
        self._minus_diagonal = -diagonal if np.array_equal(Gamma, np.diag(diagonal)) else None
        self._minus_gamma = -Gamma

    def bind(self, parameterization: Any) -> None:
        """Size a scalar :math:`\\Gamma`; check a matrix against the parameter count."""
        p = len(parameterization.names)
        if self.Gamma.shape == (0, 0):
            self._set(as_spd_matrix("Gamma", self._given, p))
        elif self.Gamma.shape != (p, p):
            raise DimensionError("Gamma", (p, p), self.Gamma.shape)

    def rates(
        self, inputs: LawInput, theta_hat: FloatArray, state: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """:math:`-\\Gamma Y^T s` (diagonal :math:`\\Gamma` elementwise)."""
        gradient = inputs.Y.T @ inputs.s
        minus = self._minus_diagonal
        return (minus * gradient if minus is not None else self._minus_gamma @ gradient), NO_STATE

    def gain(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """:math:`\\Gamma`."""
        return self.Gamma

    def lyapunov(self, theta_hat: FloatArray, theta_true: FloatArray, state: FloatArray) -> float:
        """:math:`\\tfrac12 \\tilde\\theta^T \\Gamma^{-1} \\tilde\\theta`."""
        tilde = theta_hat - theta_true
        return 0.5 * float(tilde @ self.Gamma_inv @ tilde)

    def lyapunov_rows(self, theta_hat: FloatArray, theta_true: FloatArray) -> FloatArray:
        """:meth:`lyapunov` of many rows of :math:`\\hat\\theta` at once (logs)."""
        tilde = theta_hat - theta_true
        minus = self._minus_diagonal
        if minus is not None:  # diagonal Γ: Γ⁻¹ elementwise
            return np.asarray(0.5 * (tilde * tilde / -minus).sum(axis=1))
        return np.asarray(0.5 * ((tilde @ self.Gamma_inv) * tilde).sum(axis=1))

    def symbolic(self) -> Any:
        """The compiled form (:mod:`pinadapt.control.compiled`; the engine's ``gradient.c``).

        The values are :math:`-\\Gamma`, :math:`\\Gamma^{-1}` and :math:`\\Gamma` (their
        diagonals when :math:`\\Gamma` is diagonal).
        """
        from ..compiled import LawForm

        minus = self._minus_diagonal
        if minus is not None:
            values = [minus, np.diag(self.Gamma_inv), np.diag(self.Gamma)]
        else:
            values = [self._minus_gamma, self.Gamma_inv, self.Gamma]
        array = np.concatenate([np.ravel(v) for v in values])
        return LawForm("gradient", array, {"GAMMA_FULL": int(minus is None)})
