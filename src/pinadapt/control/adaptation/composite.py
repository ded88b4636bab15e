r"""Composite adaptation: the tracking error and a torque prediction error drive the estimate.

J.-J. E. Slotine and W. Li, "Composite adaptive control of robot manipulators", Automatica
25(4), 1989. The prediction error uses the *filtered* dynamics, so that no joint acceleration
is measured or differentiated. With the momentum :math:`p = M(q)\dot q` and
:math:`\dot M = C + C^T`, the dynamics read :math:`\tau = \dot p - C^T \dot q + g`; both sides
through the first-order filter :math:`W = \lambda_f / (\mathrm{s} + \lambda_f)` give

.. math::
   \tau_f = Y_f\,\theta, \qquad
   Y_f = \lambda_f\,(Y_p - W[Y_p]) + W[Y_r],

with :math:`Y_p \theta = M(q)\dot q` and :math:`Y_r \theta = g - C^T(q, \dot q)\,\dot q`
(:math:`C^T \dot q = \dot M \dot q - C \dot q`, the first term a directional derivative of
:math:`Y_p` along :math:`\dot q`, taken by a central difference). Starting the filter of
:math:`Y_p` at :math:`Y_p(q_0, \dot q_0)` makes the identity exact from :math:`t = 0`. The law is

.. math::
   \dot{\hat\theta} = -P\,\bigl(Y^T s + \kappa\, Y_f^T (Y_f \hat\theta - \tau_f)\bigr),

with :math:`P = \Gamma` constant, or (``least_squares``) the least-squares gain with
bounded-gain forgetting :math:`\dot P = \lambda(t) P - \kappa P Y_f^T Y_f P`,
:math:`\lambda(t) = \lambda_0 (1 - \|P\|/k_0)` (Slotine and Li, *Applied Nonlinear Control*,
1991, §8.7), which keeps :math:`\|P\| \le k_0`. The state holds the information matrix
:math:`R = P^{-1}` instead, whose equation :math:`\dot R = -\lambda(t) R + \kappa Y_f^T Y_f`
is linear, so that RK4 keeps it positive definite for any :math:`\kappa` (the Riccati form in
:math:`P` is stiff for large :math:`\kappa` and loses definiteness). With
:math:`V_\theta = \tfrac12 \tilde\theta^T P^{-1} \tilde\theta`,

.. math:: \dot V = -s^T K_D s - \tfrac{\kappa}{2} \|Y_f \tilde\theta\|^2
   - \tfrac{\lambda(t)}{2} \tilde\theta^T P^{-1} \tilde\theta \le 0

while the true parameters are constant (with constant :math:`P`, the factor 1/2 on the
prediction term is 1 and the last term is absent).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from ..._validation import FloatArray, as_nonnegative_float, as_positive_float, as_spd_matrix
from ...exceptions import DimensionError, InvalidValueError
from .base import AdaptationLaw, LawInput
from .projection import tangent_cone_projection

#: Time step [s] of the central difference that gives :math:`\dot M \dot q`'s regressor.
_DIFFERENCE_STEP = 1e-6


class Composite(AdaptationLaw):
    """Composite adaptation (tracking + filtered prediction error), optionally least squares.

    Args:
        Gamma: :math:`\\Gamma`, the constant gain, or :math:`P(0)` with ``least_squares``
            (symmetric positive definite; a scalar or vector is expanded when bound).
        kappa: Weight :math:`\\kappa` of the prediction error [1/(N·m)² scaled], > 0.
        filter_rate: :math:`\\lambda_f` [1/s] of the first-order filter, > 0.
        least_squares: Adapt :math:`P` by least squares with bounded-gain forgetting.
        forgetting: :math:`\\lambda_0` [1/s], >= 0 (only with ``least_squares``).
        max_gain: :math:`k_0`, the bound on :math:`\\|P\\|` (spectral norm); default
            1000 x :math:`\\|P(0)\\|` (only with ``least_squares``).
    """

    name: ClassVar[str] = "composite"
    options: ClassVar[tuple[str, ...]] = (
        "Gamma",
        "kappa",
        "filter_rate",
        "least_squares",
        "forgetting",
        "max_gain",
    )

    def __init__(
        self,
        Gamma: ArrayLike,
        *,
        kappa: float = 100.0,
        filter_rate: float = 15.0,
        least_squares: bool = True,
        forgetting: float = 2.0,
        max_gain: float | None = None,
    ) -> None:
        self._given = Gamma
        if not np.all(np.isfinite(np.asarray(Gamma, dtype=float))):
            raise InvalidValueError("Gamma", "must be finite")
        self.Gamma: FloatArray = np.zeros((0, 0))
        self.kappa = as_positive_float("kappa", kappa)
        self.filter_rate = as_positive_float("filter_rate", filter_rate)
        if not isinstance(least_squares, bool):
            raise InvalidValueError(
                "least_squares", f"must be true or false, got {least_squares!r}"
            )
        self.least_squares = least_squares
        self.forgetting = as_nonnegative_float("forgetting", forgetting)
        self.max_gain = None if max_gain is None else as_positive_float("max_gain", max_gain)
        self._n = self._p = 0

    def bind(self, parameterization: Any) -> None:
        """Size the gain and the filter state for ``parameterization``."""
        p, n = len(parameterization.names), parameterization.nv
        self.Gamma = as_spd_matrix("Gamma", self._given, p)
        self.Gamma_inv = np.linalg.inv(self.Gamma)
        norm = float(np.linalg.eigvalsh(self.Gamma)[-1])
        if self.max_gain is None:
            self.max_gain = 1000.0 * norm
        elif self.least_squares and self.max_gain < norm:
            raise InvalidValueError(
                "max_gain", f"({self.max_gain:g}) must be at least ‖Gamma‖ = {norm:g}"
            )
        self._n, self._p = n, p

    def state_size(self) -> int:
        """Filters :math:`W[Y_p]`, :math:`W[Y_r]`, :math:`\\tau_f`, and :math:`P` if adapted."""
        n, p = self._n, self._p
        return 2 * n * (p + 1) + n + (p * p if self.least_squares else 0)

    def _split(self, state: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Views of the state: W[Y_p | b_p], W[Y_r | b_r], τ_f and R = P⁻¹ (Γ⁻¹ if constant)."""
        # Filters act on [Y | b]: the regressor and the known torque of an affine
        # parameterisation (b = 0 for a linear one), so that Y_f θ + b_f = τ_f.
        n, p = self._n, self._p
        if state.size != self.state_size():
            raise DimensionError("composite state", (self.state_size(),), state.shape)
        w = n * (p + 1)
        filt_p = state[:w].reshape(n, p + 1)
        filt_r = state[w : 2 * w].reshape(n, p + 1)
        tau_f = state[2 * w : 2 * w + n]
        P = state[2 * w + n :].reshape(p, p) if self.least_squares else self.Gamma_inv
        return filt_p, filt_r, tau_f, np.asarray(P, dtype=float)

    def initial_state(
        self, theta_hat0: FloatArray, q0: FloatArray, qdot0: FloatArray, parameterization: Any
    ) -> FloatArray:
        """:math:`W[Y_p](0) = Y_p(q_0, \\dot q_0)`, other filters 0, :math:`R(0) = \\Gamma^{-1}`."""
        Y_p = _momentum_regressor(parameterization, q0, qdot0)
        parts = [Y_p.ravel(), np.zeros(self._n * (self._p + 1)), np.zeros(self._n)]
        if self.least_squares:
            parts.append(np.asarray(self.Gamma_inv, dtype=float).ravel())
        return np.concatenate(parts)

    def rates(
        self, inputs: LawInput, theta_hat: FloatArray, state: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """Filter rates, :math:`\\dot{\\hat\\theta}` and, with least squares, :math:`\\dot P`."""
        filt_p, filt_r, tau_f, R = self._split(state)
        param, q, qdot = inputs.parameterization, inputs.q, inputs.qdot
        Y_p = _momentum_regressor(param, q, qdot)
        Y_rest = _rest_regressor(param, q, qdot)
        lam = self.filter_rate
        Y_f_aug = lam * (Y_p - filt_p) + filt_r
        Y_f = Y_f_aug[:, :-1]
        prediction = Y_f @ theta_hat + Y_f_aug[:, -1] - tau_f
        gradient = inputs.Y.T @ inputs.s + self.kappa * (Y_f.T @ prediction)
        update = -np.linalg.solve(R, gradient) if self.least_squares else -self.Gamma @ gradient
        parts = [
            (lam * (Y_p - filt_p)).ravel(),
            (lam * (Y_rest - filt_r)).ravel(),
            lam * (inputs.tau - tau_f),
        ]
        if self.least_squares:
            smallest = float(np.linalg.eigvalsh(R)[0])  # ‖P‖ = 1 / λ_min(R)
            norm = 1.0 / smallest if smallest > 0.0 else np.inf
            rate = self.forgetting * max(0.0, 1.0 - norm / float(self.max_gain or norm))
            parts.append((self.kappa * (Y_f.T @ Y_f) - rate * R).ravel())
        return update, np.concatenate(parts)

    def gain(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """:math:`P(t) = R^{-1}` (or :math:`\\Gamma`)."""
        if not self.least_squares:
            return self.Gamma
        return np.asarray(np.linalg.inv(self._split(state)[3]))

    def lyapunov(self, theta_hat: FloatArray, theta_true: FloatArray, state: FloatArray) -> float:
        """:math:`\\tfrac12 \\tilde\\theta^T P^{-1} \\tilde\\theta`."""
        tilde = theta_hat - theta_true
        return 0.5 * float(tilde @ self._split(state)[3] @ tilde)

    def project(
        self, update: FloatArray, at_lower: Any, at_upper: Any, state: FloatArray
    ) -> FloatArray:
        """The update projected onto the box's tangent cone in :math:`R = P^{-1}`'s metric.

        :func:`~pinadapt.control.adaptation.projection.tangent_cone_projection` with
        :math:`P(t)`: :math:`\\dot V \\le 0` is kept with a full gain matrix (zeroing the
        outward components would not keep it), and a component at a bound moves off it when
        the projected update points inward.
        """
        return tangent_cone_projection(update, self.gain(update, state), at_lower, at_upper)

    def constrain(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """:math:`R` made exactly symmetric again after a step."""
        if self.least_squares:
            R = self._split(state)[3]
            R[...] = 0.5 * (R + R.T)
        return state


def _augmented(param: Any, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> Any:
    """:math:`[Y \\mid b]` at ``(q, qdot, v, a)``: regressor and known torque (zero if none)."""
    Y = np.asarray(param(q, qdot, v, a))
    known = getattr(param, "known_torque", None)
    b = known(q, qdot, v, a) if known is not None else np.zeros(Y.shape[0])
    return np.column_stack((Y, b))


def _momentum_regressor(param: Any, q: FloatArray, qdot: FloatArray) -> FloatArray:
    """:math:`[Y_p \\mid b_p]` with :math:`Y_p \\theta + b_p = M(q) \\dot q`."""
    zero = np.zeros(qdot.shape)
    return np.asarray(
        _augmented(param, q, zero, zero, qdot) - _augmented(param, q, zero, zero, zero)
    )


def _rest_regressor(param: Any, q: FloatArray, qdot: FloatArray) -> FloatArray:
    """:math:`[Y_r \\mid b_r]` with :math:`Y_r \\theta + b_r = g(q) - C^T(q, \\dot q) \\dot q`.

    :math:`C^T \\dot q = \\dot M \\dot q - C \\dot q`; :math:`\\dot M \\dot q` is the derivative
    of :math:`M(q) u` along :math:`\\dot q` at fixed :math:`u = \\dot q` (central difference,
    configurations moved on their manifold).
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
        _momentum_regressor(param, forward, qdot) - _momentum_regressor(param, backward, qdot)
    ) / (2.0 * h)
    return np.asarray(Y_g - (Y_mdot - Y_c))
