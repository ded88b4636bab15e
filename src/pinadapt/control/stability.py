r"""Stability of the linearised closed loop: the gain margin of a sampled or RK4 loop.

Near the desired motion, with the estimate at the truth, the Slotine–Li torque
:math:`\tau = Y \hat\theta - K_D s` leaves for the tracking error :math:`e` of an arm with
inertia :math:`M = M(q)` frozen at a posture

.. math:: M \ddot e = u, \qquad u = -(M \Lambda + K_D)\,\hat{\dot e} - K_D \Lambda\, e,

(the first term from :math:`M \ddot q_r`, the rest from :math:`K_D s`), where
:math:`\hat{\dot e}` is the velocity error the controller sees. How the loop is closed
decides its stability:

- **continuous** (the controller in every RK4 stage, :math:`\hat{\dot e} = \dot e`): one
  plant step :math:`dt` maps the state by the RK4 polynomial
  :math:`R(dt\,A) = \sum_{j \le 4} (dt\,A)^j / j!` of the continuous closed loop :math:`A`;
- **sampled** (:class:`~pinadapt.control.digital.Sampling`): the torque is computed every
  period :math:`h` from the sample and held (zero-order hold, exact for the double
  integrator); :math:`\hat{\dot e}` is the measured velocity or the Butterworth-filtered
  backward difference of the measured position
  (:class:`~pinadapt.control.velocity.VelocityFilter`), and with ``delay`` the arm receives
  the previous period's torque. The period map then has states :math:`(e, \dot e)`, the
  previous sample, the filter's states and the delayed torque.

The loop is stable when the spectral radius of its map is below 1. Its **gain margin** is
the largest factor :math:`g` by which the feedback :math:`u` may be multiplied (an arm
lighter than its model by that factor, say) before it is not: the classical gain margin of
the sampled loop, read off its discrete-time eigenvalues (G. F. Franklin, J. D. Powell and
M. L. Workman, *Digital Control of Dynamic Systems*, 3rd ed., 1998, §7.4).
:func:`check_loop` evaluates it at postures along the desired trajectory, where :math:`M(q)`
and with it every mode of :math:`M^{-1} K_D` changes; :data:`GAIN_MARGIN` is the margin the
suggested gains keep (:func:`~pinadapt.control.gains.suggest_gains`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray
from ..model.robot import Robot
from .digital import Sampling
from .trajectory import Trajectory
from .velocity import VelocityFilter

#: The gain margin the suggested gains keep at every posture (6 dB).
GAIN_MARGIN = 2.0
#: Largest gain margin searched for [-] (beyond it a loop counts as robust).
_MARGIN_CAP = 64.0


def continuous_matrix(
    M: FloatArray, K_D: FloatArray, Lambda: FloatArray, gain: float = 1.0
) -> FloatArray:
    """The continuous closed loop :math:`\\dot x = A x`, :math:`x = (e, \\dot e)`.

    ``gain`` multiplies the whole feedback :math:`u`.
    """
    n = M.shape[0]
    M_inv_K = np.linalg.solve(M, K_D)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -gain * M_inv_K @ Lambda
    A[n:, n:] = -gain * (Lambda + M_inv_K)
    return A


def step_matrix(
    M: FloatArray,
    K_D: FloatArray,
    Lambda: FloatArray,
    *,
    dt: float,
    sampling: Sampling | None = None,
    gain: float = 1.0,
) -> FloatArray:
    """The state map of one RK4 step (continuous) or one control period (sampled).

    Args:
        M: Inertia at the posture [kg·m², kg].
        K_D: Damping gain [N·m·s/rad].
        Lambda: :math:`\\Lambda` [1/s].
        dt: The plant's RK4 step [s] (continuous loop).
        sampling: The controller's sampling, or ``None`` for the continuous loop.
        gain: Factor :math:`g` on the feedback :math:`u`.
    """
    if sampling is not None:
        return _period_matrix(M, K_D, Lambda, sampling, gain)
    hA = dt * continuous_matrix(M, K_D, Lambda, gain)
    out, term = np.eye(hA.shape[0]), np.eye(hA.shape[0])
    for j in range(1, 5):
        term = term @ hA / j
        out = out + term
    return out


def _period_matrix(
    M: FloatArray, K_D: FloatArray, Lambda: FloatArray, sampling: Sampling, g: float
) -> FloatArray:
    """One control period: ZOH plant, filter or measured velocity, optional one-period delay."""
    n, h = M.shape[0], sampling.period
    blocks = ("e", "v", "previous", "z1", "z2", "held")
    at = {name: slice(i * n, (i + 1) * n) for i, name in enumerate(blocks)}
    size, eye = len(blocks) * n, np.eye(n)

    def rows(**parts: FloatArray) -> FloatArray:
        out = np.zeros((n, size))
        for name, block in parts.items():
            out[:, at[name]] += block
        return out

    A = np.zeros((size, size))
    if sampling.velocity_filter is None:
        velocity = rows(v=eye)
    else:
        (b0, b1, b2), (_, a1, a2) = VelocityFilter(
            sampling.velocity_filter, h, order=sampling.filter_order
        ).coefficients
        difference = rows(e=eye, previous=-eye)  # b already carries the 1/h
        velocity = b0 * difference + rows(z1=eye)
        A[at["z1"]] = b1 * difference - a1 * velocity + rows(z2=eye)
        A[at["z2"]] = b2 * difference - a2 * velocity
    u = -g * ((M @ Lambda + K_D) @ velocity + K_D @ Lambda @ rows(e=eye))
    applied = rows(held=eye) if sampling.delay else u
    M_inv_applied = np.linalg.solve(M, applied)
    A[at["e"]] = rows(e=eye, v=h * eye) + 0.5 * h * h * M_inv_applied
    A[at["v"]] = rows(v=eye) + h * M_inv_applied
    A[at["previous"]] = rows(e=eye)
    A[at["held"]] = u
    return A


def spectral_radius(A: FloatArray) -> float:
    """Largest modulus of the eigenvalues of ``A``."""
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def gain_margin(
    M: FloatArray,
    K_D: FloatArray,
    Lambda: FloatArray,
    *,
    dt: float,
    sampling: Sampling | None = None,
) -> float:
    """The gain margin at one posture: 0 if unstable, at most 64 (bisection to 0.1 %)."""

    def stable(g: float) -> bool:
        return spectral_radius(step_matrix(M, K_D, Lambda, dt=dt, sampling=sampling, gain=g)) < 1

    if not stable(1.0):
        return 0.0
    low, high = 1.0, 2.0
    while stable(high):
        if high >= _MARGIN_CAP:
            return _MARGIN_CAP
        low, high = high, 2.0 * high
    while high / low > 1.001:
        middle = math.sqrt(low * high)
        low, high = (middle, high) if stable(middle) else (low, middle)
    return low


def fastest_rate(
    bandwidth: float,
    *,
    dt: float,
    sampling: Sampling | None,
    required: float = GAIN_MARGIN,
) -> float:
    """The fastest mode :math:`\\kappa` [1/s] one joint may have with the ``required`` margin.

    The joint has :math:`K_D = \\kappa M` and :math:`\\Lambda` = ``bandwidth``; the result is
    at most :math:`0.5/dt`.
    """
    one, lam = np.eye(1), bandwidth * np.eye(1)

    def keeps(rate: float) -> bool:
        A = step_matrix(one, rate * one, lam, dt=dt, sampling=sampling, gain=required)
        return spectral_radius(A) < 1

    high = 0.5 / dt
    if keeps(high):
        return high
    low = 0.0
    while high - low > 1e-4 * high:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if keeps(middle) else (low, middle)
    return low


@dataclass(frozen=True)
class LoopCheck:
    """The gain margin of a loop along a trajectory (its smallest over the postures).

    Attributes:
        margin: Smallest gain margin found (0: unstable somewhere; 64: at least that).
        time: Time [s] on the trajectory of the posture with the smallest margin.
        joints: Joints that move most in that posture's least stable mode.
        required: The margin asked for.
        loop: The loop in words (e.g. "the 1000 Hz loop with a 50 Hz order-2 velocity filter").
    """

    margin: float
    time: float
    joints: tuple[str, ...]
    required: float
    loop: str

    @property
    def passed(self) -> bool:
        """Whether the margin is at least the one required."""
        return self.margin >= self.required

    def describe(self) -> str:
        """One line: the margin, where, and which joints."""
        where = f" at t = {self.time:.3g} s"
        if self.joints:
            where += f" (mostly {', '.join(self.joints)})"
        margin = f"a gain margin of {self.margin:.3g} (required {self.required:g})"
        return f"{self.loop} has {margin}{where}"


def describe_loop(dt: float, sampling: Sampling | None) -> str:
    """The loop in words, for messages."""
    if sampling is None:
        return f"the continuous loop (RK4, dt = {dt:g} s)"
    text = f"the {sampling.rate:g} Hz loop"
    parts = []
    if sampling.velocity_filter is not None:
        cutoff, order = sampling.velocity_filter, sampling.filter_order
        parts.append(f"a {cutoff:g} Hz order-{order} velocity filter")
    if sampling.delay:
        parts.append("a one-period delay")
    return text + (" with " + " and ".join(parts) if parts else "")


def postures(robot: Robot, trajectory: Trajectory, times: FloatArray) -> list[FloatArray]:
    """The model's inertia :math:`M(q_d(t))` at each of ``times``."""
    return [robot.mass_matrix(robot.configuration(trajectory(float(t)).q)) for t in times]


def is_stable(
    masses: list[FloatArray],
    K_D: FloatArray,
    Lambda: FloatArray,
    *,
    dt: float,
    sampling: Sampling | None,
    gain: float = GAIN_MARGIN,
) -> bool:
    """Whether the loop stays stable at every posture with the feedback multiplied by ``gain``."""
    return all(
        spectral_radius(step_matrix(M, K_D, Lambda, dt=dt, sampling=sampling, gain=gain)) < 1
        for M in masses
    )


def check_loop(
    robot: Robot,
    trajectory: Trajectory,
    K_D: FloatArray,
    Lambda: FloatArray,
    *,
    dt: float,
    sampling: Sampling | None = None,
    duration: float = 10.0,
    samples: int = 200,
    required: float = GAIN_MARGIN,
) -> LoopCheck:
    """The smallest gain margin of the linearised loop at postures along ``trajectory``.

    Args:
        robot: The controller's model of the arm.
        trajectory: The desired motion, sampled at ``samples`` times over ``duration`` [s].
        K_D: Damping gain [N·m·s/rad].
        Lambda: :math:`\\Lambda` [1/s].
        dt: The plant's RK4 step [s].
        sampling: The controller's sampling, or ``None`` (continuous loop).
        duration: Time span sampled [s].
        samples: Number of postures.
        required: The margin the report compares against.
    """
    times = np.linspace(0.0, duration, max(2, samples))
    masses = postures(robot, trajectory, times)
    return margin_along(robot, times, masses, K_D, Lambda, dt, sampling, required)


def margin_along(
    robot: Robot,
    times: FloatArray,
    masses: list[FloatArray],
    K_D: FloatArray,
    Lambda: FloatArray,
    dt: float,
    sampling: Sampling | None,
    required: float = GAIN_MARGIN,
) -> LoopCheck:
    """:func:`check_loop` at given postures: inertias ``masses`` at ``times`` [s]."""
    radii = [
        spectral_radius(step_matrix(M, K_D, Lambda, dt=dt, sampling=sampling, gain=required))
        for M in masses
    ]
    worst = int(np.argmax(radii))
    M = masses[worst]
    return LoopCheck(
        margin=gain_margin(M, K_D, Lambda, dt=dt, sampling=sampling),
        time=float(times[worst]),
        joints=_fast_joints(robot, M, K_D),
        required=required,
        loop=describe_loop(dt, sampling),
    )


def _fast_joints(robot: Robot, M: FloatArray, K_D: FloatArray) -> tuple[str, ...]:
    """The joints that carry most of the fastest mode of :math:`M^{-1} K_D` (>= 25 %)."""
    values, vectors = np.linalg.eig(np.linalg.solve(M, K_D))
    mode = np.abs(vectors[:, int(np.argmax(values.real))].real)
    share = mode**2 / float(mode @ mode)
    names = robot.joint_names
    return tuple(names[i] for i in np.argsort(-share) if share[i] >= 0.25)
