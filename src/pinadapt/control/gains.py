r"""Gains scaled to an arm, for runs on robots without hand-tuned values.

The rules (documented so that runs are reproducible):

- :math:`\Lambda = \lambda I` (default :math:`\lambda = 10` 1/s; the lesson's 5 leaves twice the
  error for the same :math:`s`).
- :math:`K_D = \kappa\,(M(q^*) + \delta I)` at the trajectory's start :math:`q^*`: every mode
  of the filtered error decays at about :math:`\kappa` 1/s (default 80) or faster. The floor
  :math:`\delta = \min(0.1 \max_i M_{ii},\ \mu_{min}(r_{max}/\kappa - 1))`, with
  :math:`\mu_{min}` the smallest eigenvalue of :math:`M` along the trajectory, stiffens light
  wrist joints as far as the step allows: the fastest mode :math:`\kappa(1 + \delta/\mu_{min})`
  stays below :math:`r_{max} = 0.5/\Delta t`, well inside RK4's stability limit
  :math:`2.78/\Delta t` (:math:`\kappa` itself is capped at :math:`r_{max}`).
- :math:`\Gamma = \rho\, S\,(S \bar W_K S + \epsilon\,\lambda_{max} I)^{-1} S`, with
  :math:`\bar W_K = \frac1T \int Y^T K_D^{-1} Y\, dt` the excitation of the desired trajectory
  (:mod:`pinadapt.control.information`, :math:`v = \dot q_d, a = \ddot q_d`), :math:`S` the
  parameters' sizes (:func:`~pinadapt.control.information.parameter_scales`) and
  :math:`\lambda_{max}` the largest eigenvalue of :math:`S \bar W_K S`. For quasi-static
  :math:`s \approx -K_D^{-1} Y \tilde\theta`, :math:`\dot{\tilde\theta} \approx -\Gamma \bar
  W_K \tilde\theta`, so *every* direction the motion excites converges at about :math:`\rho`
  1/s (default 5), however weakly it is excited; directions excited less than
  :math:`\epsilon = 10^{-2}` of the best get at most :math:`1/\epsilon` times its gain, so that
  noise-like, unexcited directions are not driven hard. This is the excitation-scaled rule
  (a preconditioned gradient law; cf. the normalised least-squares gains of Slotine & Li 1991,
  *Applied Nonlinear Control*, §8.7): a motion that excites a parameter weakly gets a larger
  gain for it, not a slower estimate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray, as_positive_float
from ..exceptions import InvalidValueError
from ..model.robot import Robot
from .information import information, parameter_scales, regressor_stack, sample_weights
from .parameterization import Parameterization
from .trajectory import Trajectory

#: :math:`\epsilon`: directions excited less than this fraction of the best get the floor.
GAMMA_FLOOR = 1e-2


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
    bandwidth: float = 10.0,
    damping_rate: float = 80.0,
    adaptation_rate: float = 5.0,
    duration: float = 10.0,
    samples: int = 200,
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
    kappa = min(kappa, rate_max)  # a coarse step caps the damping rate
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
    points = [trajectory(float(t)) for t in times]
    stack = regressor_stack(
        robot,
        parameterization,
        [p.q for p in points],
        [p.qdot for p in points],
        [p.qddot for p in points],
    )
    W = information(stack, sample_weights(times), 0.5 * (K_D_inv + K_D_inv.T)) / span
    scales = parameter_scales(
        robot, parameterization.true_parameters(robot), tuple(parameterization.names)
    )
    scaled = scales[:, None] * W * scales[None, :]
    scaled = 0.5 * (scaled + scaled.T)
    top = float(np.linalg.eigvalsh(scaled)[-1])
    if not top > 0:
        raise InvalidValueError("trajectory", "excites no parameter (the arm does not move?)")
    inverse = np.linalg.inv(scaled + GAMMA_FLOOR * top * np.eye(scales.size))
    Gamma = rho * scales[:, None] * inverse * scales[None, :]
    Gamma = 0.5 * (Gamma + Gamma.T)
    return Gains(Lambda=lam * np.eye(robot.nv), K_D=K_D, Gamma=Gamma)
