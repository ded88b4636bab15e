r"""Continuous-time control, one of the loop's two ways to close the loop (the other: sampled).

The controller and its adaptation law are evaluated inside every RK4 stage (continuous-time
adaptation): the estimate :math:`\hat\theta` and the law's internal state
:math:`z` (filters, a gain matrix) are integrated with the arm's state, ``x = [q, qdot,
theta_hat, z]``. After each step :math:`\hat\theta` is clipped to its box (the controller's
:meth:`~pinadapt.SlotineLi.clip`), the law's constraint restored, and a law that integrates
its estimate in its own coordinates (``owns_estimate``, e.g. ``bregman``'s log-Cholesky chart)
sets the estimate from its state.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .._validation import FloatArray
from ..control.actuators import saturated_joints
from ..control.controller import ControlOutput, SlotineLi
from ..control.trajectory import TrajectoryPoint


class StepStart(NamedTuple):
    """What a control gives the loop at the start of a step.

    Attributes:
        tau: The torque applied from now (over the whole step when it is held).
        e: The tracking error [rad, m].
        theta: The estimate in force.
        z: The law's state in force.
        rate: The rate of the control's part of the state (empty when it has none).
    """

    tau: FloatArray
    e: FloatArray
    theta: FloatArray
    z: FloatArray
    rate: FloatArray


class ContinuousControl:
    """The controller in every RK4 stage (the proof's world).

    Args:
        controller: The controller.
        theta0: Initial estimate (in the box).
        q0: Initial configuration.
        qdot0: Initial velocity.
    """

    measuring = False

    def __init__(
        self, controller: SlotineLi, theta0: FloatArray, q0: FloatArray, qdot0: FloatArray
    ) -> None:
        law = controller.law
        self.controller, self.law, self.p = controller, law, controller.n_params
        self.state0 = np.concatenate((theta0, controller.initial_state(theta0, q0, qdot0)))
        self.stateful = law.state_size() > 0
        self.owns_estimate = self.stateful and law.owns_estimate
        self.limits = controller.torque_limits
        self.saturated = 0
        self._out: ControlOutput | None = None

    def start(
        self,
        k: int,
        t: float,
        q: FloatArray,
        qdot: FloatArray,
        extra: FloatArray,
        desired: TrajectoryPoint,
    ) -> StepStart:
        """The controller at the step's start (its output is stage 1 of the RK4 step)."""
        del k
        theta, z = extra[: self.p], extra[self.p :]
        out = self.controller(q, qdot, desired, theta, z, t)
        self._out = out
        rate = np.concatenate((out.theta_hat_dot, out.law_state_dot))
        return StepStart(out.tau, out.e, theta, z, rate)

    def tally(self, tau: FloatArray) -> None:
        """Count a step with a joint at its torque limit."""
        if self.limits is not None and saturated_joints(tau, self.limits).any():
            self.saturated += 1

    def rates(
        self, t: float, q: FloatArray, qdot: FloatArray, extra: FloatArray, desired: Any
    ) -> tuple[FloatArray, FloatArray]:
        """The torque and the rate of ``[theta_hat, z]`` in an RK4 stage."""
        out = self.controller(q, qdot, desired, extra[: self.p], extra[self.p :], t)
        return out.tau, np.concatenate((out.theta_hat_dot, out.law_state_dot))

    def end_step(self, x: FloatArray, nq: int, nv: int) -> int:
        """The box, the law's constraint and its estimate after a step (in place on ``x``).

        Returns:
            How much of ``x`` is checked for divergence: ``q``, ``qdot`` and ``theta_hat``.
        """
        th, th_end = nq + nv, nq + nv + self.p
        controller = self.controller
        if controller.bounded:
            estimate = x[th:th_end]
            np.maximum(estimate, controller.lower, out=estimate)
            np.minimum(estimate, controller.upper, out=estimate)
        if self.stateful:
            x[th_end:] = self.law.constrain(x[th:th_end], x[th_end:])
            if self.owns_estimate:  # the estimate its state stands for (e.g. bregman's chart)
                x[th:th_end] = self.law.estimate(x[th:th_end], x[th_end:])
        return th_end

    def s(self, t: float, q: FloatArray, qdot: FloatArray, desired: Any) -> FloatArray:
        """The filtered error :math:`s` of the step's start (for the Lyapunov function)."""
        del t, q, qdot, desired
        assert self._out is not None
        return self._out.s

    def statistics(self, steps: int) -> dict[str, Any]:
        """``saturated_fraction`` (share of steps with a joint at its limit) where limited."""
        if self.limits is None:
            return {}
        return {"saturated_fraction": self.saturated / max(1, steps)}
