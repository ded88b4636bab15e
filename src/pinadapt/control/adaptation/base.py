r"""The interface every adaptation law implements.

An adaptation law turns the regressor and the tracking error into the estimate's rate of
change, :math:`\dot{\hat\theta}`, and may carry an internal state :math:`z` of its own
(filters, a least-squares gain matrix) that the simulation integrates with the arm's state.
The controller (:class:`~pinadapt.SlotineLi`, :math:`\tau = Y \hat\theta - K_D s`) stays one
thing; the law is what it is handed. The controller applies its box projection to the law's
:math:`\dot{\hat\theta}` afterwards, whatever the law.

Each law also gives its term of the Lyapunov function,
:math:`V = \tfrac12 s^T M s + V_\theta(\hat\theta, \theta, z)`, so that runs can check that
:math:`V` never rises while the true parameters are constant.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple

import numpy as np

from ..._validation import FloatArray

if TYPE_CHECKING:
    from ..parameterization import Parameterization

#: The state of a law without internal state.
NO_STATE: FloatArray = np.zeros(0)


class LawInput(NamedTuple):
    """What the controller hands its law at one instant.

    Attributes:
        t: Time [s].
        q: Configuration (size ``nq``).
        qdot: Joint velocity [rad/s, m/s].
        s: Filtered tracking error :math:`s = \\dot e + \\Lambda e`.
        Y: Regressor :math:`Y(q, \\dot q, \\dot q_r, \\ddot q_r)` (``nv`` x ``p``).
        tau: Torque applied to the arm [N·m, N].
        parameterization: The parameterisation :math:`\\hat\\theta` lives in.
    """

    t: float
    q: FloatArray
    qdot: FloatArray
    s: FloatArray
    Y: FloatArray
    tau: FloatArray
    parameterization: Parameterization


class AdaptationLaw(ABC):
    """An adaptation law :math:`\\dot{\\hat\\theta} = f(Y, s, \\hat\\theta, z, \\dots)`.

    Subclasses set :attr:`name` (the CLI's ``--law`` value) and :attr:`options` (the keyword
    arguments a user may set from the command line or TOML), and implement :meth:`rates`,
    :meth:`lyapunov` and :meth:`gain`; laws with internal state also override
    :meth:`state_size`, :meth:`initial_state` and, if the state has a constraint to keep
    (symmetry of a gain matrix), :meth:`constrain`.
    """

    name: ClassVar[str]
    #: Whether the law's state determines the estimate (see :meth:`estimate`, :meth:`follow`).
    owns_estimate: ClassVar[bool] = False
    #: Options a user may set by name (CLI ``--law-option``, TOML ``[law_options]``).
    options: ClassVar[tuple[str, ...]] = ()

    def bind(self, parameterization: Parameterization) -> None:
        """Check the law against the parameterisation the controller adapts in.

        Raises:
            DimensionError: A gain has the wrong size for the parameterisation.
        """
        del parameterization

    def state_size(self) -> int:
        """Size of the law's internal state :math:`z` (0: none)."""
        return 0

    def initial_state(
        self, theta_hat0: FloatArray, q0: FloatArray, qdot0: FloatArray, parameterization: Any
    ) -> FloatArray:
        """The internal state at the start of a run."""
        del theta_hat0, q0, qdot0, parameterization
        return NO_STATE

    @abstractmethod
    def rates(
        self, inputs: LawInput, theta_hat: FloatArray, state: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """:math:`(\\dot{\\hat\\theta}, \\dot z)` before the controller's box projection."""

    @abstractmethod
    def gain(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """The matrix the law multiplies its gradient by (:math:`\\Gamma`, or :math:`P(t)`)."""

    @abstractmethod
    def lyapunov(self, theta_hat: FloatArray, theta_true: FloatArray, state: FloatArray) -> float:
        """The law's term :math:`V_\\theta` of the Lyapunov function."""

    def project(
        self, update: FloatArray, at_lower: Any, at_upper: Any, state: FloatArray
    ) -> FloatArray:
        """The update restricted to the box's tangent cone at the bounds ``θ̂`` touches.

        ``at_lower`` and ``at_upper`` mark the components at their lower and upper bounds
        (bool arrays); the controller calls this only when some of them point out of the box.
        The default zeroes those (the gradient projection of Ioannou and Sun, *Robust Adaptive
        Control*, 1996, §4.4), the tangent cone's projection in :math:`\\Gamma^{-1}`'s metric
        for a diagonal gain, which keeps :math:`\\dot V \\le 0` there. Laws with a full gain
        matrix :math:`G` override it with
        :func:`~pinadapt.control.adaptation.projection.tangent_cone_projection` in
        :math:`G^{-1}`'s metric.
        """
        update = update.copy()
        update[(at_lower & (update < 0.0)) | (at_upper & (update > 0.0))] = 0.0
        return update

    def check_period(self, period: float) -> None:
        """Check a control period [s] for the law's discrete step (default: any is fine).

        A law warns or raises where its step cannot take the period.
        """
        del period

    def period_step(
        self,
        theta_hat: FloatArray,
        state: FloatArray,
        update: FloatArray,
        state_rate: FloatArray,
        h: float,
    ) -> tuple[FloatArray, FloatArray]:
        """The estimate and the state one control period ``h`` [s] on, the rates held.

        What :class:`~pinadapt.control.digital.DigitalController` steps with its ``"euler"``
        update; ``update`` is the projected :math:`\\dot{\\hat\\theta}`. The default is
        explicit Euler, :math:`\\hat\\theta + h \\dot{\\hat\\theta}`, :math:`z + h \\dot z`; a
        law whose explicit step can overshoot takes its own discrete form.
        """
        return theta_hat + h * update, (state + h * state_rate if state.size else state)

    def constrain(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """The internal state after a step, with any constraint restored (default: as is)."""
        del theta_hat
        return state

    def follow(
        self, theta_hat: FloatArray, state: FloatArray, update: FloatArray, state_rate: FloatArray
    ) -> FloatArray:
        """The state's rate given the final :math:`\\dot{\\hat\\theta}`.

        Called after the modifications and the box projection, for laws that
        :attr:`owns_estimate`. Default: ``state_rate``.
        """
        del theta_hat, state, update
        return state_rate

    def estimate(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """The estimate the state stands for (default: ``theta_hat``).

        The simulation sets it after each step for laws that :attr:`owns_estimate` (a law
        integrated in other coordinates).
        """
        del state
        return theta_hat

    def settings(self) -> dict[str, Any]:
        """The law's name and options, JSON-ready (for summaries)."""
        out: dict[str, Any] = {"law": self.name}
        for option in self.options:
            value = getattr(self, option, None)
            out[option] = value.tolist() if isinstance(value, np.ndarray) else value
        return out
