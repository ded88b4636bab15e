r"""Gains scaled to an arm, for runs on robots without hand-tuned values.

The rules (documented so that runs are reproducible):

- :math:`\Lambda = \lambda I` (default :math:`\lambda = 5` 1/s, the lesson's).
- :math:`K_D = \kappa\,(M(q^*) + \delta I)` at the trajectory's start :math:`q^*`: every mode
  of the filtered error decays at about :math:`\kappa` 1/s (default 20) or faster. The floor
  :math:`\delta = \min(0.1 \max_i M_{ii},\ \mu_{min}(r_{max}/\kappa - 1))`, with
  :math:`\mu_{min}` the smallest eigenvalue of :math:`M` along the trajectory, stiffens light
  wrist joints as far as the step allows: the fastest mode :math:`\kappa(1 + \delta/\mu_{min})`
  stays below :math:`r_{max} = 0.5/\Delta t`, well inside RK4's stability limit
  :math:`2.78/\Delta t`.
- :math:`\Gamma_{jj} = \rho / \overline{(Y^T K_D^{-1} Y)_{jj}}`, the mean taken along the
  desired trajectory with :math:`v = \dot q_d, a = \ddot q_d`: for quasi-static :math:`s`,
  :math:`\dot{\tilde\theta} \approx -\Gamma Y^T K_D^{-1} Y \tilde\theta`, so each parameter
  adapts at about :math:`\rho` 1/s (default 1) where the motion excites it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray, as_positive_float
from ..exceptions import InvalidValueError
from ..model.robot import Robot
from .parameterization import Parameterization
from .trajectory import Trajectory


@dataclass(frozen=True)
class Gains:
    """Controller gains.

    Attributes:
        Lambda: :math:`\\Lambda` [1/s].
        K_D: :math:`K_D` [N·m·s/rad].
        Gamma: :math:`\\Gamma`.
    """

    Lambda: FloatArray
    K_D: FloatArray
    Gamma: FloatArray


def suggest_gains(
    robot: Robot,
    parameterization: Parameterization,
    trajectory: Trajectory,
    *,
    bandwidth: float = 5.0,
    damping_rate: float = 20.0,
    adaptation_rate: float = 1.0,
    duration: float = 10.0,
    samples: int = 50,
    dt: float = 1e-3,
) -> Gains:
    """Gains scaled to ``robot`` along ``trajectory`` (rules in the module docstring).

    Args:
        robot: The controller's model of the arm (nominal inertias).
        parameterization: The regressor the estimate lives in.
        trajectory: The desired motion.
        bandwidth: :math:`\\lambda` [1/s].
        damping_rate: :math:`\\kappa` [1/s].
        adaptation_rate: :math:`\\rho` [1/s].
        duration: Time span the trajectory is sampled over [s].
        samples: Number of samples.
        dt: The integration step [s] the gains must stay stable with.
    """
    lam = as_positive_float("bandwidth", bandwidth)
    kappa = as_positive_float("damping_rate", damping_rate)
    rho = as_positive_float("adaptation_rate", adaptation_rate)
    span = as_positive_float("duration", duration)
    rate_max = 0.5 / as_positive_float("dt", dt)
    times = np.linspace(0.0, span, max(2, samples))
    configurations = [robot.configuration(trajectory(float(t)).q) for t in times]
    M_start = robot.mass_matrix(configurations[0])
    mu_min = min(float(np.linalg.eigvalsh(robot.mass_matrix(q))[0]) for q in configurations)
    if mu_min <= 1e-12 * max(1.0, float(np.max(np.abs(np.diag(M_start))))):
        light = [j.name for j in robot.joints if M_start[j.idx_v, j.idx_v] <= 1e-12]
        raise InvalidValueError(
            "robot",
            "has a singular mass matrix: every moving joint must carry mass or inertia"
            + (
                f" (nothing moves with {', '.join(light)}; a link without <inertial>?)"
                if light
                else ""
            ),
        )
    delta = min(0.1 * float(np.max(np.diag(M_start))), max(0.0, mu_min * (rate_max / kappa - 1)))
    K_D = kappa * (M_start + delta * np.eye(robot.nv))
    K_D_inv = np.linalg.inv(K_D)
    p = len(parameterization.names)
    excitation = np.zeros(p)
    for t, q in zip(times, configurations, strict=True):
        point = trajectory(float(t))
        Y = parameterization(q, point.qdot, point.qdot, point.qddot)
        excitation += np.einsum("ij,ik,kj->j", Y, K_D_inv, Y)
    excitation /= times.size
    # Parameters the motion hardly excites get at most 100x the gain of the best-excited one.
    floor = 1e-2 * float(np.max(excitation)) if np.max(excitation) > 0 else 1.0
    Gamma = np.diag(rho / np.maximum(excitation, floor))
    return Gains(Lambda=lam * np.eye(robot.nv), K_D=K_D, Gamma=Gamma)
