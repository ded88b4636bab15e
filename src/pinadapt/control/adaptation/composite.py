r"""Composite adaptation: the tracking error and a torque prediction error drive the estimate.

J.-J. E. Slotine and W. Li, "Composite adaptive control of robot manipulators", Automatica
25(4), 1989. The prediction error uses the *filtered* dynamics, so that no joint acceleration
is measured or differentiated. With the momentum :math:`p = M(q)\dot q` and
:math:`\dot M = C + C^T`, the dynamics read :math:`\tau = \dot p - C^T \dot q + g`; both sides
through the first-order filter :math:`W = \lambda_f / (\mathrm{s} + \lambda_f)` give

.. math::
   \tau_f = Y_f\,\theta, \qquad
   Y_f = \lambda_f\,(Y_p - W[Y_p]) + W[Y_r],

with :math:`Y_p \theta = M(q)\dot q` and :math:`Y_r \theta = g - C^T(q, \dot q)\,\dot q`, both
exact (the parameterisation's ``momentum_regressors``, :mod:`pinadapt.model.momentum`; for one
without them, :math:`C^T \dot q = \dot M \dot q - C \dot q` with :math:`\dot M \dot q` a central
difference of :math:`Y_p`). Starting the filter of :math:`Y_p` at :math:`Y_p(q_0, \dot q_0)`
makes the identity exact from :math:`t = 0`.

**The filter's order** (``filter_order`` :math:`K`, default 2): with the filter applied
:math:`K` times, :math:`W^K = \lambda_f^K / (\mathrm s + \lambda_f)^K`, the same identity reads

.. math::
   \tau_f = W^K[\tau], \qquad
   Y_f = \lambda_f\,(W^{K-1}[Y_p] - W^K[Y_p]) + W^K[Y_r]

(:math:`W^0[Y_p] = Y_p`; :math:`K = 1` is Slotine and Li's first-order filter). It is exact for
any :math:`K`, but :math:`Y_p` is evaluated at the *measured* velocity, whose noise the first
order passes to :math:`Y_f` with the gain :math:`\lambda_f` at every frequency above
:math:`\lambda_f`; the second order rolls it off as :math:`\lambda_f^2/\omega`
(:math:`\omega` [rad/s] the noise's frequency), the state-variable filter of continuous-time
identification, whose order is at least the relative degree of the signals it differentiates
(P. C. Young, "Parameter estimation for continuous-time models — a survey", Automatica 17(1),
1981). On the Panda at 1 kHz with 1e-4 rad position noise and a 50 Hz
velocity filter the first order's estimate wanders by about 1.5 (the norm of
:math:`\hat\theta - \theta`) per second and its after-payload RMS is 4.6 x gradient's; the
second order's estimate moves about as much as without noise (0.2–0.6 per second) and its
RMS is 0.75 x
gradient's. The law is

.. math::
   \dot{\hat\theta} = -P\,\bigl(Y^T s + \kappa\, Y_f^T (Y_f \hat\theta - \tau_f)\bigr),

with :math:`P = \Gamma` constant, or (``least_squares``) the least-squares gain with
bounded-gain forgetting :math:`\dot P = \lambda(t) P - \kappa P Y_f^T Y_f P`,
:math:`\lambda(t) = \lambda_0 (1 - \|P\|/k_0)` (Slotine and Li, *Applied Nonlinear Control*,
1991, §8.7), which keeps :math:`\|P\| \le k_0`. The state holds the information matrix
:math:`R = P^{-1}` instead, whose equation :math:`\dot R = -\lambda(t) R + \kappa Y_f^T Y_f`
is linear, so that RK4 keeps it positive definite for any :math:`\kappa` (the Riccati form in
:math:`P` is stiff for large :math:`\kappa` and loses definiteness). With
:math:`V_\theta = \tfrac12 \tilde\theta^T R\, \tilde\theta` and
:math:`V = \tfrac12 s^T M s + V_\theta`,

.. math:: \dot V = -s^T K_D s - \tfrac{\kappa}{2} \|Y_f \tilde\theta\|^2
   - \tfrac{\lambda(t)}{2} \tilde\theta^T R\, \tilde\theta \le 0

while the true parameters are constant (with constant :math:`P`, :math:`R = \Gamma^{-1}`, the
factor 1/2 on the prediction term is 1 and the last term is absent). The box keeps this through
the tangent-cone projection in :math:`R`'s metric (:meth:`Composite.project`).

**A change of the arm** (a payload) breaks the identity twice: the filters hold torques of the
old arm, and :math:`R` holds information about it, so least squares explains the new torques
with the directions it knows least and the estimate runs into the box. The law detects the
change from its own prediction error and restarts both (covariance resetting: G. C. Goodwin and
K. S. Sin, *Adaptive Filtering, Prediction and Control*, 1984, least squares with covariance
resetting; P. A. Ioannou and J. Sun, *Robust Adaptive Control*, 1996, §4.3; Slotine and Li
1991, §8.7). Its rates are in units of :math:`\lambda_m = \lambda_f / K` (``monitor_rate``:
:math:`K` stages at :math:`\lambda_f` lag about as one at :math:`\lambda_f/K`):

- the statistic :math:`\nu = c\,\varepsilon^T (I + c\,Y_f P Y_f^T)^{-1} \varepsilon`,
  :math:`\varepsilon = Y_f \hat\theta + b_f - \tau_f`, :math:`c = \kappa/\lambda_f`, is the
  part of :math:`2 V_\theta` the prediction error shows (:math:`\nu \le \tilde\theta^T R
  \tilde\theta` while :math:`\varepsilon = Y_f \tilde\theta`). A change makes its fast mean
  :math:`\bar\nu_f` (rate :math:`\lambda_m`) jump above ``change_threshold`` times its slow
  geometric mean :math:`\bar\nu_s` (:math:`\ln \bar\nu_s` follows :math:`\ln(\bar\nu_f +
  \nu_0)` at rate :math:`\lambda_m/5`; :math:`\nu_0` the statistic of an error of
  :math:`10^{-6} \|\tau_f\|`), a test on the residual's level against its own recent level
  (F. Gustafsson, *Adaptive Filtering and Change Detection*, 2000). Detection waits
  :math:`10/\lambda_m` after the start and after each restart, while :math:`\bar\nu_s`
  follows :math:`\bar\nu_f`.
- At a change the gain opens, :math:`P := P + \Gamma + \rho_0 I` (``reset_gain``
  :math:`\rho_0`, default 0): the initial gain is added back, the Kalman filter's answer to a
  detected jump (process noise added to the covariance, where Goodwin and Sin reset :math:`P`
  to a multiple of :math:`I`). Adding keeps what the arm's motion left open (replacing
  :math:`P` by :math:`\Gamma` closes the weakly excited directions again: 0.93 against 0.05
  on the physical replay), and :math:`R` only shrinks, so :math:`V_\theta` never rises at a
  restart, false alarms included. (An isotropic :math:`\rho_0 I` in mixed units can make the
  strongly excited directions too fast for a control period: on UR5 at 1 kHz,
  :math:`\rho_0 = 0.01\|\Gamma\|` made the tracking after a payload 5 x worse.)
- The filters restart: every filter gets the extra rate :math:`\mu(t) = 50 \lambda_m r(t)`,
  :math:`\dot r = -5 \lambda_m r`, :math:`r := 1`, pulling them to their values at
  :math:`t = 0` (:math:`W^j[Y_p] \to Y_p`, :math:`W^j[Y_r], W^j[\tau] \to 0`) without needing
  :math:`Y_p` at the restart. The identity's error at stage :math:`j`,
  :math:`d_j = W^j[\tau] - \lambda_f (W^{j-1}[Y_p] - W^j[Y_p])\theta - W^j[Y_r]\theta` (known
  torques included), then obeys :math:`\dot d_j = \lambda_f d_{j-1} - (\lambda_f + \mu) d_j`,
  :math:`d_0 = 0`, exactly, so the old arm's torques weigh about :math:`e^{-\int \mu} =
  e^{-10}` after the restart, and without a change every :math:`d_j` stays 0.
  Its peak rate :math:`\lambda_f + 50 \lambda_m` (780 1/s by default) needs steps, or
  control periods, below :math:`2/(\lambda_f + 50 \lambda_m)` (2.6 ms);
  :meth:`Composite.check_period` warns of a longer control period.

So :math:`V = \tfrac12 s^T M s + \tfrac12 \tilde\theta^T R\, \tilde\theta` never rises while
the true parameters stay constant (restarts included); after a change it may, until the
restart has flushed the old arm's torques from the filters.
"""

from __future__ import annotations

import math
import warnings
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from ..._validation import FloatArray, as_nonnegative_float, as_positive_float, as_spd_matrix
from ...exceptions import DimensionError, GainWarning, InvalidValueError
from .base import AdaptationLaw, LawInput
from .momentum_form import momentum_form as momentum_form
from .momentum_form import momentum_regressor as momentum_regressor
from .momentum_form import rest_regressor as rest_regressor
from .projection import tangent_cone_projection

#: The restart's peak extra filter rate and its decay rate, in units of :math:`\lambda_f/K`
#: (the old data weigh :math:`e^{-50/5}` after it).
_RESTART_RATE, _RESTART_DECAY = 50.0, 5.0
#: Slow mean of the change statistic: its rate in units of :math:`\lambda_f/K`.
_SLOW_RATE = 0.2
#: Detection waits this many monitor time constants :math:`K/\lambda_f` after a (re)start.
_HOLD = 10.0
#: Prediction errors below this share of the filtered torque are never a change.
_FLOOR = 1e-6
#: The filter's orders :math:`K` (``filter_order``).
FILTER_ORDERS = (1, 2)
#: The monitor's entries at the end of the state: fast mean, log of the slow mean, restart,
#: hold time [s], and the forgetting rate λ(t) [1/s] held over the step.
_MONITOR = 5


class Composite(AdaptationLaw):
    """Composite adaptation (tracking + filtered prediction error), optionally least squares.

    Args:
        Gamma: :math:`\\Gamma`, the constant gain, or :math:`P(0)` with ``least_squares``
            (symmetric positive definite; a scalar or vector is expanded when bound).
        kappa: Weight :math:`\\kappa` of the prediction error [1/(N·m)² scaled], > 0.
        filter_rate: :math:`\\lambda_f` [1/s] of each first-order stage, > 0 (default
            :math:`15 K`: :math:`K` stages at :math:`15 K` lag about as one at 15).
        least_squares: Adapt :math:`P` by least squares with bounded-gain forgetting.
        forgetting: :math:`\\lambda_0` [1/s], >= 0 (only with ``least_squares``; the
            command line's runs use 0 where the measured positions are noisy:
            :func:`~pinadapt.simulation.experiment.law_for_loop`).
        max_gain: :math:`k_0`, the bound on :math:`\\|P\\|` (spectral norm); default
            1000 x :math:`\\|P(0)\\|` (only with ``least_squares``).
        reset_gain: :math:`\\rho_0` >= 0: a detected change opens the gain to
            :math:`P + \\Gamma + \\rho_0 I` (default 0: :math:`P + \\Gamma`; only with
            ``least_squares``).
        change_threshold: Ratio of the fast to the slow mean of the normalised prediction
            error that counts as a change of the arm, > 1; 0 never restarts (the filters nor
            the gain).
        filter_order: :math:`K`, how many times the filter is applied: 1 (Slotine and Li's
            first-order filter) or 2 (default; rolls off the measured velocity's noise).
    """

    name: ClassVar[str] = "composite"
    options: ClassVar[tuple[str, ...]] = (
        "Gamma",
        "kappa",
        "filter_rate",
        "least_squares",
        "forgetting",
        "max_gain",
        "reset_gain",
        "change_threshold",
        "filter_order",
    )

    def __init__(
        self,
        Gamma: ArrayLike,
        *,
        kappa: float = 100.0,
        filter_rate: float | None = None,
        least_squares: bool = True,
        forgetting: float = 2.0,
        max_gain: float | None = None,
        reset_gain: float = 0.0,
        change_threshold: float = 20.0,
        filter_order: int = 2,
    ) -> None:
        self._given = Gamma
        if not np.all(np.isfinite(np.asarray(Gamma, dtype=float))):
            raise InvalidValueError("Gamma", "must be finite")
        self.Gamma: FloatArray = np.zeros((0, 0))
        self.kappa = as_positive_float("kappa", kappa)
        if not isinstance(least_squares, bool):
            raise InvalidValueError(
                "least_squares", f"must be true or false, got {least_squares!r}"
            )
        self.least_squares = least_squares
        self.forgetting = as_nonnegative_float("forgetting", forgetting)
        self.max_gain = None if max_gain is None else as_positive_float("max_gain", max_gain)
        self.reset_gain = as_nonnegative_float("reset_gain", reset_gain)
        self.change_threshold = as_nonnegative_float("change_threshold", change_threshold)
        if 0.0 < self.change_threshold <= 1.0:
            raise InvalidValueError(
                "change_threshold", f"must be > 1 (or 0: never), got {change_threshold}"
            )
        if isinstance(filter_order, bool) or filter_order not in FILTER_ORDERS:
            raise InvalidValueError(
                "filter_order",
                f"must be one of {', '.join(map(str, FILTER_ORDERS))}, got {filter_order!r}",
            )
        self.filter_order = int(filter_order)
        rate = 15.0 * self.filter_order if filter_rate is None else filter_rate
        self.filter_rate = as_positive_float("filter_rate", rate)
        #: :math:`\\lambda_f / K` [1/s], the rate the change monitor and the restart run at.
        self.monitor_rate = self.filter_rate / self.filter_order
        self._n = self._p = 0

    def bind(self, parameterization: Any) -> None:
        """Size the gain and the filter state for ``parameterization``."""
        p, n = len(parameterization.names), parameterization.nv
        self.Gamma = as_spd_matrix("Gamma", self._given, p)
        self.Gamma_inv: FloatArray = np.asarray(np.linalg.inv(self.Gamma), dtype=float)
        norm = float(np.linalg.eigvalsh(self.Gamma)[-1])
        if self.max_gain is None:
            self.max_gain = 1000.0 * norm
        elif self.least_squares and self.max_gain < norm:
            raise InvalidValueError(
                "max_gain", f"({self.max_gain:g}) must be at least ‖Gamma‖ = {norm:g}"
            )
        self._reset = self.Gamma + self.reset_gain * np.eye(p)
        self._n, self._p = n, p

    def state_size(self) -> int:
        """Filters :math:`W^j[Y_p]`, :math:`W^j[Y_r]`, :math:`W^j[\\tau]`, :math:`R`, monitor.

        The filters are :math:`j = 1..K`, :math:`R` is there if adapted. The monitor holds
        the change statistic's fast mean, the logarithm of its slow mean, the
        restart :math:`r`, the time [s] detection is still held, and :math:`\\lambda(t)`.
        """
        n, p, k = self._n, self._p, self.filter_order
        return k * (2 * n * (p + 1) + n) + (p * p if self.least_squares else 0) + _MONITOR

    def _split(
        self, state: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """Views: W^j[Y_p | b_p], W^j[Y_r | b_r] (K x n x (p+1)), W^j[τ], R = P⁻¹, monitor.

        W^j[τ] is K x n; R is Γ⁻¹ without least squares.
        """
        # Filters act on [Y | b]: the regressor and the known torque of an affine
        # parameterisation (b = 0 for a linear one), so that Y_f θ + b_f = τ_f.
        n, p, k = self._n, self._p, self.filter_order
        if state.size != self.state_size():
            raise DimensionError("composite state", (self.state_size(),), state.shape)
        w = k * n * (p + 1)
        filt_p = state[:w].reshape(k, n, p + 1)
        filt_r = state[w : 2 * w].reshape(k, n, p + 1)
        tau_f = state[2 * w : 2 * w + k * n].reshape(k, n)
        end = state.size - _MONITOR
        R = state[2 * w + k * n : end].reshape(p, p) if self.least_squares else self.Gamma_inv
        return filt_p, filt_r, tau_f, np.asarray(R, dtype=float), state[end:]

    def initial_state(
        self, theta_hat0: FloatArray, q0: FloatArray, qdot0: FloatArray, parameterization: Any
    ) -> FloatArray:
        """:math:`W^j[Y_p](0) = Y_p(q_0, \\dot q_0)`, other filters 0, :math:`R(0) = \\Gamma^{-1}`.

        The monitor starts at rest: means 0, no restart under way, detection held for
        :math:`10/\\lambda_m = 10 K/\\lambda_f`.
        """
        Y_p, _ = momentum_form(parameterization, q0, qdot0)
        k = self.filter_order
        parts = [np.tile(Y_p.ravel(), k), np.zeros(k * self._n * (self._p + 2))]
        if self.least_squares:
            parts.append(np.asarray(self.Gamma_inv, dtype=float).ravel())
        forgetting = self._forgetting(self.Gamma_inv) if self.least_squares else 0.0
        parts.append(np.array([0.0, math.log(1e-300), 0.0, self._hold(), forgetting]))
        return np.concatenate(parts)

    def _hold(self) -> float:
        """Time [s] detection waits after a (re)start: :data:`_HOLD` monitor time constants."""
        return _HOLD / self.monitor_rate

    def rates(
        self, inputs: LawInput, theta_hat: FloatArray, state: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """Filter rates, :math:`\\dot{\\hat\\theta}`, :math:`\\dot R` and the monitor's rates."""
        filt_p, filt_r, tau_f, R, monitor = self._split(state)
        Y_p, Y_rest = momentum_form(inputs.parameterization, inputs.q, inputs.qdot)
        lam = self.filter_rate
        into_p = np.concatenate((Y_p[None], filt_p[:-1]))  # W^{j-1}[Y_p], j = 1..K
        Y_f_aug = lam * (into_p[-1] - filt_p[-1]) + filt_r[-1]
        Y_f = Y_f_aug[:, :-1]
        prediction = Y_f @ theta_hat + Y_f_aug[:, -1] - tau_f[-1]
        gradient = inputs.Y.T @ inputs.s + self.kappa * (Y_f.T @ prediction)
        if self.least_squares:
            solved = np.linalg.solve(R, np.column_stack((gradient, Y_f.T)))
            update, gain_Y = -solved[:, 0], solved[:, 1:]
        else:
            update, gain_Y = -self.Gamma @ gradient, self.Gamma @ Y_f.T
        restart = _RESTART_RATE * self.monitor_rate * monitor[2]  # μ(t)
        into_r = np.concatenate((Y_rest[None], filt_r[:-1]))
        into_tau = np.concatenate((inputs.tau[None], tau_f[:-1]))
        parts = [
            (lam * (into_p - filt_p) + restart * (Y_p - filt_p)).ravel(),
            (lam * into_r - (lam + restart) * filt_r).ravel(),
            (lam * into_tau - (lam + restart) * tau_f).ravel(),
        ]
        if self.least_squares:  # Ṙ = κ Y_fᵀ Y_f − λ(t) R
            parts.append((self.kappa * (Y_f.T @ Y_f) - monitor[4] * R).ravel())
        statistic = self._statistic(prediction, Y_f @ gain_Y)
        parts.append(self._monitor_rate(monitor, statistic, self._floor(tau_f[-1])))
        return update, np.concatenate(parts)

    def check_period(self, period: float) -> None:
        """Warn of a control period [s] at which a restart's filters are unstable.

        The restart's peak rate :math:`\\lambda_f + 50 \\lambda_m` times the period must stay
        below 2, the bound of the explicit Euler update (the ``"rk4"`` update's is 2.785, so
        the check is conservative there). A run without a restart is not affected, hence a
        warning (:class:`~pinadapt.exceptions.GainWarning`); the filters' own rate
        :math:`\\lambda_f` is checked with it, as part of the peak.
        """
        peak = self.filter_rate + _RESTART_RATE * self.monitor_rate
        if self.change_threshold and peak * period >= 2.0:
            largest = 2.0 / ((1.0 + _RESTART_RATE / self.filter_order) * period)
            warnings.warn(
                f"the composite law's filter_rate ({self.filter_rate:g} 1/s) is too fast for a "
                f"control period of {1e3 * period:g} ms: a restart of its filters (peak rate "
                f"{peak:g} 1/s) would be unstable; use filter_rate < {largest:.3g}, a faster "
                "control rate, or change_threshold=0 (no restarts)",
                GainWarning,
                stacklevel=3,
            )

    def period_step(
        self,
        theta_hat: FloatArray,
        state: FloatArray,
        update: FloatArray,
        state_rate: FloatArray,
        h: float,
    ) -> tuple[FloatArray, FloatArray]:
        r"""One control period of least squares in the a-posteriori form (else explicit Euler).

        The state steps by explicit Euler, :math:`R_{k+1} = (1 - h\lambda) R_k + h\kappa Y_f^T
        Y_f`, and the estimate with the gain after the step,
        :math:`\hat\theta_{k+1} = \hat\theta_k + h\,P_{k+1} R_k \dot{\hat\theta}_k`
        (:math:`= \hat\theta_k - h P_{k+1} g_k`, :math:`g_k` the gradient of
        :meth:`rates`): the discrete recursive least squares whose gain includes the sample
        it is computed from (G. C. Goodwin and K. S. Sin, *Adaptive Filtering, Prediction and
        Control*, 1984, §3.3). Its prediction term contracts for any :math:`P_k`: the
        eigenvalues of :math:`h\kappa P_{k+1} Y_f^T Y_f` lie in :math:`[0, 1]` while
        :math:`h\lambda < 1`. With the gain before the step they are unbounded, and just
        after a restart opens :math:`P` they reach hundreds on the Panda at 1 kHz, which
        throws the estimate far from the arm.
        """
        state_next = state + h * state_rate
        if not self.least_squares:
            return theta_hat + h * update, state_next
        R_now, R_next = self._split(state)[3], self._split(state_next)[3]
        # P_{k+1} R_k u = u - P_{k+1} (R_{k+1} - R_k) u: the solve gives a small correction
        # (the same in the compiled engine's composite.c)
        correction = np.linalg.solve(0.5 * (R_next + R_next.T), (R_next - R_now) @ update)
        return theta_hat + h * (update - correction), state_next

    def _forgetting(self, R: FloatArray) -> float:
        """Bounded-gain forgetting :math:`\\lambda = \\lambda_0 (1 - \\|P\\|/k_0)^+` at ``R``."""
        smallest = float(np.linalg.eigvalsh(R)[0])  # ‖P‖ = 1 / λ_min(R)
        norm = 1.0 / smallest if smallest > 0.0 else np.inf
        return self.forgetting * max(0.0, 1.0 - norm / float(self.max_gain or norm))

    def _statistic(self, prediction: FloatArray, covariance: FloatArray) -> float:
        """The change statistic :math:`\\nu` (module docstring) of the prediction error."""
        c = self.kappa / self.filter_rate
        weight = c * covariance
        weight.flat[:: prediction.size + 1] += 1.0  # I + c Y_f P Y_fᵀ
        return c * float(prediction @ np.linalg.solve(weight, prediction))

    def _monitor_rate(self, monitor: FloatArray, statistic: float, floor: float) -> FloatArray:
        """Rates of the fast mean, the slow mean's logarithm, the restart and the hold time."""
        lam = self.monitor_rate
        fast, log_slow, restart = monitor[0], monitor[1], monitor[2]
        return np.array(
            [
                lam * (statistic - fast),
                _SLOW_RATE * lam * (math.log(max(fast, 0.0) + floor) - log_slow),
                -_RESTART_DECAY * lam * restart,
                -1.0 if monitor[3] > 0.0 else 0.0,
                0.0,
            ]
        )

    def _floor(self, tau_f: FloatArray) -> float:
        """The statistic of a prediction error of :data:`_FLOOR` x the filtered torque (> 0)."""
        return self.kappa / self.filter_rate * _FLOOR**2 * float(tau_f @ tau_f) + 1e-300

    def gain(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """:math:`P(t) = R^{-1}` (or :math:`\\Gamma`)."""
        if not self.least_squares:
            return self.Gamma
        return np.asarray(np.linalg.inv(self._split(state)[3]))

    def lyapunov(self, theta_hat: FloatArray, theta_true: FloatArray, state: FloatArray) -> float:
        """:math:`\\tfrac12 \\tilde\\theta^T R\\, \\tilde\\theta`, :math:`R = P^{-1}` (or Γ⁻¹)."""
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
        """:math:`R` made exactly symmetric again, :math:`\\lambda(t)` updated; a change restarts.

        While detection is held (after the start and each restart) the slow mean follows the
        fast one; after, a fast mean above ``change_threshold`` times the slow (geometric)
        mean, and above the floor, is a change. The forgetting rate is evaluated here, after
        each step, and held over the next (any :math:`\\lambda(t) \\ge 0` keeps
        :math:`\\dot V \\le 0`; evaluating it once per step spares three eigenvalue solves).
        """
        _, _, tau_f, R, monitor = self._split(state)
        if self.least_squares:
            R[...] = 0.5 * (R + R.T)
        floor = self._floor(tau_f[-1])
        level = math.log(max(monitor[0], 0.0) + floor)
        monitor[3] = max(monitor[3], 0.0)
        if monitor[3] > 0.0:
            monitor[1] = level
        elif self.change_threshold and level > math.log(self.change_threshold) + monitor[1]:
            self._restart(R, monitor, level)
        if self.least_squares:
            monitor[4] = self._forgetting(R)
        return state

    def _restart(self, R: FloatArray, monitor: FloatArray, level: float) -> None:
        """:math:`P := P + \\Gamma + \\rho_0 I` and the filters' restart (in place)."""
        if self.least_squares:
            gain = np.linalg.inv(R) + self._reset
            R[...] = np.linalg.inv(0.5 * (gain + gain.T))
        monitor[1] = level
        monitor[2] = 1.0
        monitor[3] = self._hold()

    def symbolic(self) -> Any:
        """The compiled form (:mod:`pinadapt.control.compiled`; the engine's ``composite.c``).

        Values: :math:`\\kappa, \\lambda_f, \\lambda_0, k_0`, the change threshold, the hold
        [s], :math:`\\lambda(0)` at :math:`\\Gamma^{-1}`, the filter's order, then :math:`\\Gamma`,
        :math:`\\Gamma^{-1}` and :math:`\\Gamma + \\rho_0 I`. The momentum regressors come
        from the parameterisation's compiled form.
        """
        from ..compiled import LawForm

        forgetting0 = self._forgetting(self.Gamma_inv) if self.least_squares else 0.0
        head = [
            self.kappa, self.filter_rate, self.forgetting, float(self.max_gain or 0.0),
            self.change_threshold, self._hold(), forgetting0, float(self.filter_order),
        ]  # fmt: skip
        values = np.concatenate(
            [np.array(head), self.Gamma.ravel(), self.Gamma_inv.ravel(), self._reset.ravel()]
        )
        return LawForm(
            "composite", values, {"LEAST_SQUARES": int(self.least_squares)}, self.state_size()
        )
