r"""The gradient law of Slotine and Li.

.. math:: \dot{\hat\theta} = -\Gamma\, Y^T(q, \dot q, \dot q_r, \ddot q_r)\, s,
   \qquad V_\theta = \tfrac12 \tilde\theta^T \Gamma^{-1} \tilde\theta,

so that with :math:`V = \tfrac12 s^T M s + V_\theta`, :math:`\dot V = -s^T K_D s \le 0`
(J.-J. E. Slotine and W. Li, "On the adaptive control of robot manipulators", Int. J. Robotics
Research 6(3), 1987). The controller's box projection keeps this inequality (P. A. Ioannou
and J. Sun, *Robust Adaptive Control*, 1996, §4.4).
"""

from __future__ import annotations

from collections.abc import Callable
from types import SimpleNamespace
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

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`).

        The values are :math:`-\\Gamma` then :math:`\\Gamma^{-1}` (diagonals when
        :math:`\\Gamma` is diagonal). ``build(P)`` gives an object whose
        ``rates(Y, s, theta_hat)`` is :meth:`rates`'s :math:`-\\Gamma Y^T s` (and
        ``rates_from(Y^T s, theta_hat)`` the same from the product), and whose
        ``lyapunov(theta_hat, theta_true)`` is :meth:`lyapunov`, as CasADi expressions.
        """
        minus = self._minus_diagonal
        diagonal = minus is not None
        p = self.Gamma.shape[0]
        if minus is not None:
            values = np.concatenate((minus, np.diag(self.Gamma_inv)))
        else:
            values = np.concatenate((self._minus_gamma.ravel(), self.Gamma_inv.ravel()))
        size = p if diagonal else p * p

        def build(P: Any) -> Any:
            import casadi as ca

            gain, inverse = P[:size], P[size:]

            def rates_from(gradient: Any, theta_hat: Any) -> Any:
                """:math:`-\\Gamma g` from :math:`g = Y^T s`."""
                if diagonal:
                    return gain * gradient
                return ca.mtimes(ca.reshape(gain, p, p).T, gradient)

            def rates(Y: Any, s: Any, theta_hat: Any) -> Any:
                return rates_from(ca.mtimes(Y.T, s), theta_hat)

            def lyapunov(theta_hat: Any, theta_true: Any) -> Any:
                tilde = theta_hat - theta_true
                if diagonal:
                    return 0.5 * ca.dot(tilde, inverse * tilde)
                return 0.5 * ca.dot(tilde, ca.mtimes(ca.reshape(inverse, p, p).T, tilde))

            return SimpleNamespace(rates=rates, rates_from=rates_from, lyapunov=lyapunov)

        return ("gradient", diagonal, 2), np.array(values, dtype=float), build
