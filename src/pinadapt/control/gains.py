r"""Gains scaled to an arm, for runs on robots without hand-tuned values.

The rules (documented so that runs are reproducible):

- :math:`\Lambda = \lambda I` (default :math:`\lambda = 10` 1/s; the lesson's 5 leaves twice the
  error for the same :math:`s`).
- :math:`K_D` starts at :math:`\kappa\,(\hat M(q^*) + \delta I)` at the trajectory's start
  :math:`q^*`, where every mode of the filtered error (the eigenvalues of :math:`M^{-1} K_D`)
  then decays at :math:`\kappa` 1/s (default 80) or faster, and is clipped along the
  trajectory. :math:`\hat M = M` of the arm alone, or of the arm carrying the payload it is
  to carry when one is given (the controller still has to learn it): damping sized to the
  arm alone cannot hold a payload that outweighs a light wrist, or a light arm. The floor
  :math:`\delta = 0.1 \max_i M_{ii}(q^*)` (of the arm alone) stiffens light wrist joints; each
  direction keeps as much of it as the step allows at its own inertia.
- The clip: at each sampled posture :math:`q_k` in turn, with :math:`M_k = M(q_k)` of the arm
  alone, :math:`K_D V = M_k V \Omega` and :math:`V^T M_k V = I`,
  :math:`K_D \leftarrow M_k V \min(\Omega, r_{max}) V^T M_k`. It lowers :math:`K_D` only along
  the modes of :math:`M_k^{-1} K_D` faster than :math:`r_{max} = 0.5/\Delta t` and never
  raises it, so no mode at any sampled posture is faster than :math:`r_{max}`, well inside
  RK4's stability limit :math:`2.78/\Delta t` (:math:`\kappa` itself is capped at
  :math:`r_{max}`). A direction along which the arm's inertia changes by more than
  :math:`r_{max}/\kappa` over the motion (joints that align at some posture) is slower than
  :math:`\kappa` at its heavy postures.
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

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray, as_positive_float
from ..exceptions import InvalidValueError
from ..model.payload import Payload
from ..model.robot import Robot
from .information import information, parameter_scales, regressor_stack, sample_weights
from .parameterization import Parameterization
from .trajectory import Trajectory

#: :math:`\epsilon`: directions excited less than this fraction of the best get the floor.
GAMMA_FLOOR = 1e-2
#: :math:`\delta` of :math:`K_D`'s floor, as a fraction of the largest joint inertia.
DAMPING_FLOOR = 0.1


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
    payload: Payload | None = None,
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
        payload: The payload the arm is to carry, if known: :math:`K_D` is sized for the arm
            carrying it (and stays stable without it).
    """
    lam = as_positive_float("bandwidth", bandwidth)
    kappa = as_positive_float("damping_rate", damping_rate)
    rho = as_positive_float("adaptation_rate", adaptation_rate)
    span = as_positive_float("duration", duration)
    rate_max = 0.5 / as_positive_float("dt", dt)
    kappa = min(kappa, rate_max)  # a coarse step caps the damping rate
    times = np.linspace(0.0, span, max(2, samples))
    masses = [robot.mass_matrix(robot.configuration(trajectory(float(t)).q)) for t in times]
    _check_masses(robot, masses)
    start = masses[0]
    if payload is not None:
        start = robot.with_payload(payload).mass_matrix(robot.configuration(trajectory(0.0).q))
    K_D = _damping(start, masses, kappa, rate_max)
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


def _damping(
    start: FloatArray, masses: Sequence[FloatArray], rate: float, rate_max: float
) -> FloatArray:
    """:math:`\\kappa(\\hat M(q^*) + \\delta I)` clipped at ``masses`` (module docstring).

    Args:
        start: :math:`\\hat M(q^*)`, the (loaded) arm's mass matrix at the start.
        masses: :math:`M(q_k)` of the arm alone at the sampled postures, the start first.
        rate: :math:`\\kappa` [1/s], at most ``rate_max``.
        rate_max: :math:`r_{max}` [1/s], the fastest mode allowed at any sampled posture.
    """
    delta = DAMPING_FLOOR * float(np.max(np.diag(masses[0])))
    K_D = rate * (start + delta * np.eye(start.shape[0]))
    for M in masses:
        K_D = _clip(K_D, M, rate_max)
    return K_D


def _clip(K: FloatArray, M: FloatArray, rate_max: float) -> FloatArray:
    """``K`` with every mode of :math:`M^{-1} K` capped at ``rate_max`` [1/s].

    The modes are the generalised eigenvalues :math:`\\Omega` of :math:`(K, M)`:
    :math:`K V = M V \\Omega` with :math:`V^T M V = I`, so :math:`K = M V \\Omega V^T M`, and
    :math:`M V \\min(\\Omega, r_{max}) V^T M` lies below both :math:`K` and :math:`r_{max} M`
    (Loewner order).
    """
    import scipy.linalg

    omega, V = scipy.linalg.eigh(K, M)
    if omega[-1] <= rate_max:
        return K
    MV = M @ V
    out = (MV * np.minimum(omega, rate_max)) @ MV.T
    return np.asarray(0.5 * (out + out.T))


def _check_masses(robot: Robot, masses: Sequence[FloatArray]) -> None:
    """Refuse a mass matrix that is singular somewhere along the motion."""
    M_start = masses[0]
    mu_min = min(float(np.linalg.eigvalsh(M)[0]) for M in masses)
    if mu_min > 1e-12 * max(1.0, float(np.max(np.abs(np.diag(M_start))))):
        return
    light = [j.name for j in robot.joints if M_start[j.idx_v, j.idx_v] <= 1e-12]
    raise InvalidValueError(
        "robot",
        "has a singular mass matrix: every moving joint must carry mass or inertia"
        + (
            f" (nothing moves with {', '.join(light)}; a link without <inertial>?)" if light else ""
        ),
    )
