r"""The Slotine–Li adaptive controller with box projection.

With :math:`e = q \ominus q_d` and :math:`\dot e = \dot q - \dot q_d`,

.. math::
   \dot q_r = \dot q_d - \Lambda e,\quad \ddot q_r = \ddot q_d - \Lambda \dot e,\quad
   s = \dot q - \dot q_r = \dot e + \Lambda e,

   \tau = Y(q, \dot q, \dot q_r, \ddot q_r)\,\hat\theta - K_D s,\qquad
   \dot{\hat\theta} = \mathrm{Proj}\left(f(Y, s, \hat\theta, z, \dots)\right),

with :math:`f` the adaptation law (:mod:`pinadapt.control.adaptation`; by default the gradient
law :math:`-\Gamma Y^T s` of Slotine and Li 1987). The projection is the law's, onto the
tangent cone of the box :math:`[\theta_{min}, \theta_{max}]` at the bounds :math:`\hat\theta`
touches: by default it zeroes each update component that points out;
a law with a full gain projects in its metric (:meth:`AdaptationLaw.project`). The simulation
also clips :math:`\hat\theta` to the box after each step. With the
gradient law and constant true parameters in the box,
:math:`V = \tfrac12 s^T M s + \tfrac12 \tilde\theta^T \Gamma^{-1} \tilde\theta` then satisfies
:math:`\dot V \le -s^T K_D s`; every law gives its own parameter term of :math:`V`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_spd_matrix
from ..exceptions import DimensionError, InvalidValueError, did_you_mean
from .actuators import as_torque_limits, saturated_joints
from .adaptation import AdaptationLaw, Gradient, LawInput
from .adaptation.base import NO_STATE
from .parameterization import Parameterization, check_parameterization
from .trajectory import TrajectoryPoint

#: Where the law's regressor takes its acceleration (``SlotineLi(adaptation_acceleration=)``):
#: the reference :math:`\ddot q_r` of the torque, or the desired :math:`\ddot q_d`.
ADAPTATION_ACCELERATIONS = ("reference", "desired")


def check_adaptation_acceleration(value: object) -> str:
    """``value`` if it is one of :data:`ADAPTATION_ACCELERATIONS`.

    Raises:
        InvalidValueError: It is not (the message lists them and suggests the closest).
    """
    if value not in ADAPTATION_ACCELERATIONS:
        raise InvalidValueError(
            "adaptation_acceleration",
            f"must be one of {', '.join(ADAPTATION_ACCELERATIONS)}, got {value!r}"
            + did_you_mean(str(value), ADAPTATION_ACCELERATIONS),
        )
    return str(value)


class ControlOutput(NamedTuple):
    """Everything the controller computes at one instant.

    Attributes:
        tau: Joint torques [N·m, N].
        theta_hat_dot: Projected parameter update :math:`\\dot{\\hat\\theta}`.
        e: Position error :math:`q \\ominus q_d` [rad, m].
        edot: Velocity error [rad/s, m/s].
        s: Filtered error :math:`\\dot e + \\Lambda e`.
        qdot_r: Reference velocity.
        qddot_r: Reference acceleration.
        law_state_dot: Rate of the adaptation law's internal state (empty when it has none).
        law_input: What the law was handed (for a discrete-time update that re-evaluates the
            law over a control period with its inputs held).
    """

    tau: FloatArray
    theta_hat_dot: FloatArray
    e: FloatArray
    edot: FloatArray
    s: FloatArray
    qdot_r: FloatArray
    qddot_r: FloatArray
    law_state_dot: FloatArray = NO_STATE
    law_input: LawInput | None = None


class SlotineLi:
    """Slotine–Li adaptive tracking controller, with a pluggable adaptation law.

    Args:
        parameterization: The regressor the estimate lives in (e.g. ``BaseParameterization``).
        Lambda: :math:`\\Lambda` [1/s], symmetric positive definite: scalar, diagonal or matrix.
        K_D: :math:`K_D` [N·m·s/rad], symmetric positive definite.
        Gamma: :math:`\\Gamma` of the gradient law (p x p, symmetric positive definite); the
            shorthand for ``law=Gradient(Gamma)``.
        law: The adaptation law (:mod:`pinadapt.control.adaptation`); give it or ``Gamma``.
        lower: Lower bounds of :math:`\\hat\\theta` (default: none).
        upper: Upper bounds of :math:`\\hat\\theta` (default: none).
        torque_limits: :math:`\\bar\\tau` [N·m, N], one positive value per joint (``inf``:
            unlimited; default none): the torque is saturated to :math:`\\pm\\bar\\tau`
            (:mod:`pinadapt.control.actuators`).
        saturation_aware: Freeze adaptation on the saturated joints' contribution (zero
            their rows of :math:`s` in the law's input); only with ``torque_limits``.
        adaptation_acceleration: The acceleration in the law's regressor (one of
            :data:`ADAPTATION_ACCELERATIONS`): ``"reference"`` (default) hands the law the
            torque's own :math:`Y(q, \\dot q, \\dot q_r, \\ddot q_r)`; ``"desired"`` hands it
            :math:`Y(q, \\dot q, \\dot q_r, \\ddot q_d)`, without the :math:`-\\Lambda \\dot e`
            of :math:`\\ddot q_r`. With a measured velocity's noise :math:`\\dot e_n`, that term
            and :math:`s` carry the same noise, so :math:`Y^T s` has a mean
            :math:`\\propto -\\Lambda\\,\\mathrm{E}[\\dot e_n \\dot e_n^T]` in the inertia
            parameters' rows and the estimate drifts at :math:`\\Gamma \\Lambda \\sigma^2`,
            fastest where :math:`\\Gamma` is largest (the weakly excited directions). The
            desired acceleration's regressor is free of that term (its Coriolis columns still
            pair :math:`\\dot q`'s noise with :math:`s`, a smaller mean of order
            :math:`\\sigma^2 |\\dot q_r|`); N. Sadegh and R. Horowitz, "Stability and
            robustness analysis of a class of adaptive controllers for robotic manipulators",
            IJRR 9(3), 1990, evaluate the whole regressor on the desired trajectory (there to
            compute it ahead) and bound the same kind of cross term. The price is the cross
            term :math:`-s^T \\tilde M \\Lambda \\dot e` in :math:`\\dot V` (:math:`\\tilde M`
            the inertia estimate's error), which :math:`K_D` must dominate, so stability holds
            for estimates in a neighbourhood of the truth (the box bounds :math:`\\tilde M`)
            rather than for every one.

    Raises:
        InvalidValueError: A gain is not symmetric positive definite or not finite, a lower
            bound exceeds its upper bound, neither or both of ``Gamma`` and ``law`` are given,
            or ``parameterization`` lacks what a parameterisation needs.
        DimensionError: A gain or bound has the wrong size.
    """

    def __init__(
        self,
        parameterization: Parameterization,
        *,
        Lambda: ArrayLike,
        K_D: ArrayLike,
        Gamma: ArrayLike | None = None,
        law: AdaptationLaw | None = None,
        lower: ArrayLike | None = None,
        upper: ArrayLike | None = None,
        torque_limits: ArrayLike | None = None,
        saturation_aware: bool = False,
        adaptation_acceleration: str = "reference",
    ) -> None:
        check_parameterization(parameterization)
        n, p = parameterization.nv, len(parameterization.names)
        self.parameterization = parameterization
        self.n_params = p
        self.Lambda = as_spd_matrix("Lambda", Lambda, n)
        self.K_D = as_spd_matrix("K_D", K_D, n)
        if (Gamma is None) == (law is None):
            raise InvalidValueError(
                "Gamma/law", "give exactly one: Gamma (the gradient law) or law=<AdaptationLaw>"
            )
        if law is None:
            law = Gradient(as_spd_matrix("Gamma", Gamma, p))  # type: ignore[arg-type]
        elif not isinstance(law, AdaptationLaw):
            raise InvalidValueError(
                "law", f"must be an AdaptationLaw (see pinadapt.LAWS), got {type(law).__name__}"
            )
        law.bind(parameterization)
        self.law = law
        self._follow = law.follow if law.owns_estimate else None
        self.lower = np.full(p, -np.inf) if lower is None else _bound("lower", lower, p)
        self.upper = np.full(p, np.inf) if upper is None else _bound("upper", upper, p)
        if np.any(self.lower > self.upper):
            bad = np.flatnonzero(self.lower > self.upper).tolist()
            raise InvalidValueError("lower", f"exceeds 'upper' at indices {bad}")
        self._lambda_diagonal = _diagonal(self.Lambda)
        self._k_d_diagonal = _diagonal(self.K_D)
        self._bounded = bool(np.any(np.isfinite(self.lower)) or np.any(np.isfinite(self.upper)))
        # The faces the projection tests: an estimate within 1e-12 (relative) of a bound is on
        # it, so that one rounding either side decides nothing (the compiled engine's too).
        self._touch_lower = _touch(self.lower, 1.0)
        self._touch_upper = _touch(self.upper, -1.0)
        self.torque_limits: FloatArray | None = None
        if torque_limits is not None:
            names = getattr(getattr(parameterization, "robot", None), "joint_names", None)
            self.torque_limits = as_torque_limits(
                torque_limits, tuple(names) if names else tuple(f"joint{i + 1}" for i in range(n))
            )
        if not isinstance(saturation_aware, bool):
            raise InvalidValueError(
                "saturation_aware", f"must be true or false, got {saturation_aware!r}"
            )
        if saturation_aware and self.torque_limits is None:
            raise InvalidValueError("saturation_aware", "needs torque_limits")
        self.saturation_aware = saturation_aware
        self.adaptation_acceleration = check_adaptation_acceleration(adaptation_acceleration)
        # Optional fast entry of a parameterisation: the regressor from (q̇ ± v)/2.
        self._split = getattr(parameterization, "split", None)
        # Optional known part of an affine parameterisation (Y θ + b).
        self._known = getattr(parameterization, "known_torque", None)
        robot = getattr(parameterization, "robot", None)
        # Continuous joints need the manifold difference; elsewhere q - q_d is exact.
        self._robot = robot if robot is not None and robot.nq != robot.nv else None

    @property
    def Gamma(self) -> FloatArray:
        """:math:`\\Gamma` of the law (its constant gain, or the initial one)."""
        gamma: FloatArray = getattr(self.law, "Gamma")  # noqa: B009 (laws without it raise)
        return gamma

    @property
    def Gamma_inv(self) -> FloatArray:
        """:math:`\\Gamma^{-1}`."""
        return np.asarray(np.linalg.inv(self.Gamma))

    def error(self, q: FloatArray, q_d: FloatArray) -> FloatArray:
        """Position error :math:`e = q \\ominus q_d` [rad, m].

        ``q`` is a configuration, ``q_d`` joint coordinates; continuous joints use
        ``pin.difference``, so their error is the shortest angle.
        """
        if self._robot is None:
            return q - q_d
        return self._robot.difference(self._robot.configuration(q_d), q)

    def initial_state(
        self, theta_hat0: FloatArray, q0: FloatArray, qdot0: FloatArray
    ) -> FloatArray:
        """The adaptation law's internal state at the start of a run."""
        state = self.law.initial_state(theta_hat0, q0, qdot0, self.parameterization)
        return np.asarray(state, dtype=float)

    def __call__(
        self,
        q: FloatArray,
        qdot: FloatArray,
        desired: TrajectoryPoint,
        theta_hat: FloatArray,
        state: FloatArray = NO_STATE,
        t: float = 0.0,
        applied: FloatArray | None = None,
    ) -> ControlOutput:
        """Torque and projected update at state ``(q, qdot)`` with estimate ``theta_hat``.

        ``state`` is the adaptation law's internal state (see :meth:`initial_state`).
        ``applied`` is the torque the arm receives now when it is not this command (a
        computation delay); the law is handed it instead of the command.
        """
        # This is the hot path of every simulation stage: diagonal gains are applied
        # elementwise, and the projection only runs when the estimate touches the box.
        q_d, qdot_d, qddot_d = desired
        e = q - q_d if self._robot is None else self.error(q, q_d)
        edot = qdot - qdot_d
        lam = self._lambda_diagonal
        if lam is not None:
            qdot_r = qdot_d - lam * e
            qddot_r = qddot_d - lam * edot
        else:
            qdot_r = qdot_d - self.Lambda @ e
            qddot_r = qddot_d - self.Lambda @ edot
        s = qdot - qdot_r
        split = self._split
        if split is not None:
            y = 0.5 * s  # = (qdot - qdot_r) / 2
            Y = split(q, qdot - y, y, qddot_r)
        else:
            Y = self.parameterization(q, qdot, qdot_r, qddot_r)
        kd = self._k_d_diagonal
        tau = Y @ theta_hat - (kd * s if kd is not None else self.K_D @ s)
        if self._known is not None:
            tau = tau + self._known(q, qdot, qdot_r, qddot_r)
        s_law, tau_law = s, tau
        limits = self.torque_limits
        if limits is not None:
            tau = np.clip(tau, -limits, limits)
            tau_law = tau
        if applied is not None:
            tau_law = applied
        if self.saturation_aware:
            saturated = saturated_joints(tau_law, limits)  # type: ignore[arg-type]
            if saturated.any():
                s_law = np.where(saturated, 0.0, s)
        if self.adaptation_acceleration == "desired":
            Y = split(q, qdot - y, y, qddot_d) if split is not None else (
                self.parameterization(q, qdot, qdot_r, qddot_d)
            )  # fmt: skip
        inputs = LawInput(t, q, qdot, s_law, Y, tau_law, self.parameterization)
        update, state_dot = self.law.rates(inputs, theta_hat, state)
        if self._bounded:  # inline: this is the hot path (same as law_projection)
            at_lower, at_upper = theta_hat <= self._touch_lower, theta_hat >= self._touch_upper
            touching = np.count_nonzero(at_lower) or np.count_nonzero(at_upper)  # cheap first
            if touching and ((at_lower & (update < 0.0)) | (at_upper & (update > 0.0))).any():
                update = self.law.project(update, at_lower, at_upper, state)
        if self._follow is not None:  # a law integrated in its own coordinates
            state_dot = self._follow(theta_hat, state, update, state_dot)
        return ControlOutput(tau, update, e, edot, s, qdot_r, qddot_r, state_dot, inputs)

    def law_rates(
        self, inputs: LawInput, theta_hat: FloatArray, state: FloatArray = NO_STATE
    ) -> tuple[FloatArray, FloatArray]:
        """The law's projected :math:`\\dot{\\hat\\theta}` and :math:`\\dot z` for given inputs."""
        update, state_dot = self.law.rates(inputs, theta_hat, state)
        if self._bounded:
            update = self.law_projection(theta_hat, update, state)
        if self._follow is not None:
            state_dot = self._follow(theta_hat, state, update, state_dot)
        return update, state_dot

    def law_projection(
        self, theta_hat: FloatArray, update: FloatArray, state: FloatArray
    ) -> FloatArray:
        """The law's projection onto the box's tangent cone at ``theta_hat``, if needed."""
        at_lower, at_upper = theta_hat <= self._touch_lower, theta_hat >= self._touch_upper
        touching = np.count_nonzero(at_lower) or np.count_nonzero(at_upper)  # cheap test first
        if touching and ((at_lower & (update < 0.0)) | (at_upper & (update > 0.0))).any():
            update = self.law.project(update, at_lower, at_upper, state)
        return update

    def project(self, theta_hat: FloatArray, update: FloatArray) -> FloatArray:
        """Zero the update components that point out of the box at its bounds (a new array)."""
        return self._project(theta_hat, update, copy=True)

    def _project(self, theta_hat: FloatArray, update: FloatArray, *, copy: bool) -> FloatArray:
        at_lower, at_upper = theta_hat <= self._touch_lower, theta_hat >= self._touch_upper
        if np.count_nonzero(at_lower) or np.count_nonzero(at_upper):  # cheap test first
            out = (at_lower & (update < 0.0)) | (at_upper & (update > 0.0))
            if copy:
                update = update.copy()
            update[out] = 0.0
        return update

    @property
    def bounded(self) -> bool:
        """Whether :math:`\\hat\\theta` has any finite bound."""
        return self._bounded

    def clip(self, theta_hat: FloatArray) -> FloatArray:
        """:math:`\\hat\\theta` clipped to the box."""
        if not self._bounded:
            return theta_hat
        return np.clip(theta_hat, self.lower, self.upper)

    def symbolic(self) -> Any:
        """The compiled form (:mod:`pinadapt.control.compiled`): switches and values.

        The gains (diagonals when diagonal), the box (:math:`\\pm\\infty` where unbounded)
        and the torque limits (:math:`\\infty` where none) are runtime values; the engine's
        ``controller.c`` runs :meth:`__call__`'s equations in the same order.
        """
        from .compiled import ControllerForm

        n = self.parameterization.nv
        gains = {
            "lambda": (self._lambda_diagonal, self.Lambda),
            "kd": (self._k_d_diagonal, self.K_D),
        }
        limits = np.full(n, np.inf) if self.torque_limits is None else self.torque_limits
        switches = {
            "LAMBDA_FULL": int(self._lambda_diagonal is None),
            "KD_FULL": int(self._k_d_diagonal is None),
            "BOUNDED": int(self._bounded),
            "LIMITED": int(self.torque_limits is not None),
            "SAT_AWARE": int(self.saturation_aware),
            "DESIRED_ACCELERATION": int(self.adaptation_acceleration == "desired"),
        }
        blocks = {name: (d if d is not None else full) for name, (d, full) in gains.items()}
        blocks |= {"lower": self.lower, "upper": self.upper, "limits": limits}
        return ControllerForm(switches, {k: np.asarray(v, dtype=float) for k, v in blocks.items()})

    def lyapunov(
        self,
        s: FloatArray,
        M: FloatArray,
        theta_tilde: FloatArray,
        *,
        theta_hat: FloatArray | None = None,
        state: FloatArray = NO_STATE,
    ) -> float:
        """The Lyapunov function :math:`V = \\tfrac12 s^T M s + V_\\theta`.

        :math:`V_\\theta` is the law's term (for the gradient law,
        :math:`\\tfrac12 \\tilde\\theta^T \\Gamma^{-1} \\tilde\\theta`), evaluated at
        :math:`\\tilde\\theta = \\hat\\theta - \\theta`; laws whose term depends on
        :math:`\\hat\\theta` itself need ``theta_hat``.
        """
        hat = theta_tilde if theta_hat is None else theta_hat
        truth = hat - theta_tilde
        return 0.5 * float(s @ M @ s) + self.law.lyapunov(hat, truth, state)


def _diagonal(matrix: FloatArray) -> FloatArray | None:
    """The diagonal of a diagonal matrix, or ``None`` for a full one."""
    diagonal = np.diag(matrix).copy()
    return diagonal if np.array_equal(matrix, np.diag(diagonal)) else None


def _touch(bounds: FloatArray, side: float) -> FloatArray:
    """``bounds`` moved by ``side`` x 1e-12 (1 + |bound|) into the box; infinite ones kept."""
    finite = np.isfinite(bounds)
    moved = bounds.copy()
    moved[finite] += side * 1e-12 * (1.0 + np.abs(bounds[finite]))
    return moved


def _bound(name: str, value: ArrayLike, size: int) -> FloatArray:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(size, float(array))
    if array.shape != (size,):
        raise DimensionError(name, (size,), array.shape)
    if np.any(np.isnan(array)):
        raise InvalidValueError(name, "must not be NaN (use ±inf for no bound)")
    return array.copy()
