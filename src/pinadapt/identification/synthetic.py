r"""A synthetic log of a known arm, to check the identification (and to practise on).

The torques are the inverse dynamics along a trajectory, with no closed loop:
``pin.rnea`` of a copy of the arm's model whose ``armature`` is set (``rnea`` includes it),
plus viscous and smoothed Coulomb friction
(:func:`~pinadapt.control.friction.friction_torque`) and a constant offset. Samples are
taken at jittered times :math:`t_{k+1} = t_k + h\,(1 + u_k)`, :math:`u_k` uniform in
:math:`\pm` ``jitter``; the positions get white noise (``position_noise`` [rad, m], e.g. an
encoder's quantisation) and the torques white noise (``torque_noise`` [N·m, N]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_nonnegative_float, as_positive_float, as_vector
from ..control.friction import DEFAULT_SMOOTHING, friction_torque
from ..control.trajectory import Trajectory
from ..model.robot import Robot
from .log import Log


@dataclass(frozen=True)
class Sampling:
    """How a synthetic log is sampled and measured (module docstring).

    Attributes:
        rate: Nominal sampling rate [Hz].
        jitter: Relative jitter of the steps, in [0, 1).
        position_noise: Standard deviation of the position noise [rad, m].
        torque_noise: Standard deviation of the torque noise [N·m, N].
        velocities: Also log the (noise-free) velocities.
        start: Time of the first sample [s].
        seed: Seed of the jitter and the noise.
    """

    rate: float = 1000.0
    jitter: float = 0.0
    position_noise: float = 0.0
    torque_noise: float = 0.0
    velocities: bool = False
    start: float = 0.0
    seed: int = 0


def synthetic_log(
    robot: Robot,
    trajectory: Trajectory,
    duration: float,
    sampling: Sampling | None = None,
    *,
    viscous: ArrayLike = 0.0,
    coulomb: ArrayLike = 0.0,
    armature: ArrayLike = 0.0,
    offset: ArrayLike = 0.0,
    smoothing: float = DEFAULT_SMOOTHING,
) -> Log:
    """Sample ``trajectory`` on ``robot`` (module docstring).

    Args:
        robot: The true arm.
        trajectory: The motion (``q, qdot, qddot`` at any time).
        duration: Length [s].
        sampling: Rate, jitter, noise, velocities, start and seed; default 1 kHz, exact.
        viscous: :math:`F_v` per joint (or one value).
        coulomb: :math:`F_c` per joint.
        armature: Rotor inertia per joint [kg·m², kg].
        offset: Torque offset per joint [N·m, N].
        smoothing: :math:`v_s` of the Coulomb term.
    """
    how = sampling if sampling is not None else Sampling()
    span = as_positive_float("duration", duration)
    step = 1.0 / as_positive_float("rate", how.rate)
    spread = as_nonnegative_float("jitter", how.jitter)
    rng = np.random.default_rng(how.seed)
    count = int(np.ceil(span / step * 1.5)) + 2
    times = how.start + np.concatenate(
        ([0.0], np.cumsum(step * (1 + rng.uniform(-spread, spread, count))))
    )
    times = times[times <= how.start + span]
    n = robot.nv
    model = pin.Model(robot.model)
    model.armature = as_vector("armature", armature, n)
    data = model.createData()
    Fv, Fc, tau0 = (
        as_vector(k, v, n)
        for k, v in (("viscous", viscous), ("coulomb", coulomb), ("offset", offset))
    )
    q, qdot, tau = (np.empty((times.size, n)) for _ in range(3))
    for k, t in enumerate(times):
        point = trajectory(float(t))
        q[k], qdot[k] = point.q, point.qdot
        x = robot.configuration(point.q)
        tau[k] = pin.rnea(model, data, x, point.qdot, point.qddot)
    tau += friction_torque(qdot, Fv, Fc, smoothing) + tau0
    tau += as_nonnegative_float("torque_noise", how.torque_noise) * rng.standard_normal(tau.shape)
    measured = q + as_nonnegative_float("position_noise", how.position_noise) * rng.standard_normal(
        q.shape
    )
    return Log(
        t=times,
        q=measured,
        tau=tau,
        qdot=qdot.copy() if how.velocities else None,
        joint_names=robot.joint_names,
        segments=((0, times.size),),
        source=f"synthetic {robot.name}",
    )
