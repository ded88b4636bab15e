r"""The sampled-data extension of the loop: sensors, the deployable controller, a held torque.

With a :class:`~pinadapt.control.digital.Sampling`, :func:`~pinadapt.simulation.loop.simulate`
keeps its one RK4 loop over plant steps :math:`dt` and changes two things:

- every :math:`m = h / dt` steps (a control instant; :math:`m` must be a whole number), the
  :class:`~pinadapt.control.digital.DigitalController` — the object one deploys — reads the
  :class:`~pinadapt.simulation.sensors.Sensors`' measurement of the true configuration (and
  the true velocity when it has no velocity filter) and returns a torque, advancing its own
  estimate in discrete time;
- between control instants the torque is held (zero-order hold) and RK4 integrates the
  plant's :math:`(q, \dot q)` alone.

:class:`SampledControl` does the control-instant work and keeps its statistics: the share of
control periods with any joint saturated, and the RMS per joint of the measurement-induced
torque noise :math:`\tau(q_m, \hat{\dot q}) - \tau(q, \dot q)` (both
with the same estimate, at the same instant).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._validation import FloatArray
from ..control.actuators import saturated_joints
from ..control.controller import ControlOutput, SlotineLi
from ..control.digital import DigitalController, Sampling
from ..control.trajectory import Trajectory, TrajectoryPoint
from ..exceptions import InvalidValueError
from .continuous import StepStart
from .plant import Plant
from .records import DIVERGENCE_LIMIT, DivergedError
from .sensors import Sensors

#: Relative tolerance on h / dt being a whole number.
_RATIO_TOLERANCE = 1e-9


def steps_per_period(period: float, dt: float) -> int:
    """:math:`m = h / dt`, a whole number >= 1.

    Raises:
        InvalidValueError: :math:`h / dt` is not a whole number (both are given).
    """
    ratio = period / dt
    every = round(ratio)
    if every < 1 or abs(ratio - every) > _RATIO_TOLERANCE * max(1.0, ratio):
        raise InvalidValueError(
            "control rate",
            f"its period {period:.9g} s is not a whole number of plant steps dt = {dt:.9g} s"
            f" (ratio {ratio:.9g}); choose a rate of 1/(m·dt) Hz, e.g."
            f" {1.0 / (max(1, every) * dt):.9g}",
        )
    return every


class SampledControl:
    """Sampled control: the deployable controller at its control instants, its torque held.

    Args:
        plant: The true arm (its readings come from ``sensors``).
        controller: The controller the deployable one runs.
        trajectory: The desired motion.
        sampling: The controller's sampling.
        sensors: The position sensors (default exact).
        theta_hat0: Initial estimate.
        dt: The plant's step [s] (the control period must be a whole number of it).
    """

    state0: FloatArray = np.zeros(0)

    def __init__(
        self,
        plant: Plant,
        controller: SlotineLi,
        trajectory: Trajectory,
        *,
        sampling: Sampling,
        sensors: Sensors | None,
        theta_hat0: FloatArray,
        dt: float,
    ) -> None:
        self.every = steps_per_period(sampling.period, dt)
        self.plant, self.controller = plant, controller
        self.digital = DigitalController(
            controller, trajectory, theta_hat0=theta_hat0, sampling=sampling
        )
        self.sensors = sensors if sensors is not None else Sensors()
        self.sensors.reset()
        self.measuring = not self.sensors.ideal or sampling.velocity_filter is not None
        n = plant.nv
        robot = getattr(plant, "robot", None)
        self._configuration = robot.configuration if plant.nq != n and robot is not None else None
        self.limits = controller.torque_limits
        self.tau = np.zeros(n)
        self.theta: FloatArray = self.digital.theta_hat
        self.state: FloatArray = np.zeros(0)
        self.q_measured, self.qdot_measured = np.zeros(n), np.zeros(n)
        self.noise_sq, self.samples, self.saturated = np.zeros(n), 0, 0

    def start(
        self,
        k: int,
        t: float,
        q: FloatArray,
        qdot: FloatArray,
        extra: FloatArray,
        desired: TrajectoryPoint,
    ) -> StepStart:
        """At a control instant the controller steps; the torque held otherwise.

        Raises:
            DivergedError: The estimate blew up at this control instant.
        """
        del extra
        if k % self.every == 0:  # a control instant
            self.sample(t, q, qdot, desired)
            estimate = self.digital.theta_hat
            if not float(estimate @ estimate) < DIVERGENCE_LIMIT**2:
                raise DivergedError(t, "theta_hat", estimate)
        e = self.controller.error(q, desired.q)
        return StepStart(self.tau, e, self.theta, self.state, self.state0)

    def tally(self, tau: FloatArray) -> None:
        """Saturation is counted per control period (in :meth:`sample`)."""
        del tau

    def rates(
        self, t: float, q: FloatArray, qdot: FloatArray, extra: FloatArray, desired: Any
    ) -> tuple[FloatArray, FloatArray]:
        """The held torque (the control has no state of its own in ``x``)."""
        del t, q, qdot, extra, desired
        return self.tau, self.state0

    def end_step(self, x: FloatArray, nq: int, nv: int) -> int:
        """Nothing to restore: the estimate lives in the deployable controller."""
        del nq, nv
        return x.shape[0]

    def sample(self, t: float, q: FloatArray, qdot: FloatArray, desired: TrajectoryPoint) -> None:
        """One control instant: measure, let the deployable controller step, keep statistics."""
        digital = self.digital
        if self.sensors.ideal:
            q_m, reading = q, self.plant.angles(q)
        else:
            reading = self.sensors.measure(self.plant.angles(q))
            q_m = reading if self._configuration is None else self._configuration(reading)
        theta = digital.theta_hat
        # With a velocity filter the controller sees positions only; else also the velocity.
        tau = digital.step(t, q_m) if digital.filter is not None else digital.step(t, q_m, qdot)
        self.theta, self.state = theta, digital.sample_state
        self.tau = tau
        self.q_measured, self.qdot_measured = reading, digital.velocity
        self.samples += 1
        if self.measuring:
            truth = self.true_output(t, q, qdot, desired)
            difference = digital.command - truth.tau
            self.noise_sq += difference * difference
        if self.limits is not None and saturated_joints(tau, self.limits).any():
            self.saturated += 1

    def true_output(
        self, t: float, q: FloatArray, qdot: FloatArray, desired: TrajectoryPoint
    ) -> ControlOutput:
        """The controller at the true state, with the estimate of the current period."""
        applied = self.digital.sample_applied
        return self.controller(q, qdot, desired, self.theta, self.state, t, applied)

    def s(self, t: float, q: FloatArray, qdot: FloatArray, desired: Any) -> FloatArray:
        """:math:`s` at the true state (for the Lyapunov function)."""
        return self.true_output(t, q, qdot, desired).s

    def statistics(self, steps: int) -> dict[str, Any]:
        """``saturated_fraction``, ``torque_noise_rms`` and ``control_period``."""
        del steps
        count = self.samples
        return {
            "saturated_fraction": (self.saturated / count if count else math.nan)
            if self.limits is not None
            else None,
            "torque_noise_rms": (np.sqrt(self.noise_sq / count) if count else None)
            if self.measuring
            else np.zeros(self.noise_sq.shape),
            "control_period": self.digital.period,
        }
