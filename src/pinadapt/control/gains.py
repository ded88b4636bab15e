r"""Gains scaled to an arm and to the loop it runs in, for robots without hand-tuned values.

The rules (documented so that runs are reproducible):

- :math:`\Lambda = \lambda I` (default :math:`\lambda = 10` 1/s; :math:`\lambda = 5` leaves
  twice the error for the same :math:`s`).
- :math:`K_D` starts at :math:`\kappa\,(M(q^*) + \delta I)` at the trajectory's start
  :math:`q^*` (:math:`\kappa` default 200 1/s; the floor :math:`\delta = 0.1 \max_i
  M_{ii}(q^*)` stiffens light wrist joints), where every mode of the filtered error (the
  eigenvalues of :math:`M^{-1} K_D`) decays at :math:`\kappa` 1/s or faster. It is then
  clipped at each of the postures the motion passes through (:func:`clip_modes`): lowered
  only along the modes faster than :math:`r_{max} = \min(1.5\,\kappa,\ 0.5/\Delta t,\
  r_{loop})`, never raised. The joints' inertias change along a motion (by more than 10× on
  the Panda's designed one), and a :math:`K_D` sized at one posture would be far too stiff
  at another; after the clip no mode is faster than :math:`r_{max}` anywhere, and
  :math:`K_D` does not depend on the step unless the step is coarse (:math:`0.5/\Delta t` is
  well inside RK4's stability limit :math:`2.78/\Delta t`). :math:`r_{loop}` is the fastest
  mode one joint may have in a sampled loop with a gain margin of 2 through its zero-order
  hold, velocity filter and delay (:func:`~pinadapt.control.stability.fastest_rate`; about
  140 1/s at 1 kHz with a 50 Hz second-order filter); the rule's :math:`\kappa` is capped at
  :math:`\min(0.5/\Delta t, r_{loop})`. A direction along which the inertia changes by more
  than :math:`r_{max}/\kappa` over the motion (joints that align at some posture) is slower
  than :math:`\kappa` at its heavy postures.
- **The loop check.** The linearised closed loop (:mod:`pinadapt.control.stability`: RK4 steps,
  or the sampled loop with its hold, filter and delay) must keep a gain margin of
  :data:`~pinadapt.control.stability.GAIN_MARGIN` (6 dB) at every posture sampled. Where the
  rule's own :math:`\kappa` does not, it is lowered (and :math:`\lambda`, should even a vanishing
  :math:`\kappa` not suffice) until it does, and :attr:`Gains.limited` says so; a
  :math:`\lambda` or :math:`\kappa` given explicitly is kept, with a :class:`GainWarning`
  naming the margin.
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

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validation import FloatArray, as_positive_float
from ..exceptions import GainWarning, InvalidValueError
from ..model.robot import Robot
from ..settings import default
from .digital import Sampling
from .information import information, parameter_scales, regressor_stack, sample_weights
from .parameterization import Parameterization
from .stability import (
    GAIN_MARGIN,
    LoopCheck,
    describe_loop,
    fastest_rate,
    is_stable,
    margin_along,
    postures,
)
from .trajectory import Trajectory

#: :math:`\epsilon`: directions excited less than this fraction of the best get the floor.
GAMMA_FLOOR = 1e-2
#: :math:`\delta` of :math:`K_D`'s floor, as a fraction of the largest joint inertia at
#: :math:`q^*`.
DAMPING_FLOOR = 0.1
#: The fastest mode allowed, as a multiple of :math:`\kappa` (light joints stiffened by the
#: floor reach at most this).
DAMPING_SPREAD = 1.5


@dataclass(frozen=True)
class GainOptions:
    """The gain rule's rates (``None``: the rule's default, from :mod:`pinadapt.settings`).

    A rate given here is the user's: the rule keeps it and warns when the loop check fails,
    where it lowers its own defaults.

    Attributes:
        bandwidth: :math:`\\lambda` of :math:`\\Lambda = \\lambda I` [1/s] (default 10).
        damping_rate: :math:`\\kappa` of :math:`K_D` [1/s] (default 200, capped by the loop).
        adaptation_rate: :math:`\\rho` of :math:`\\Gamma` [1/s] (default 5).
    """

    bandwidth: float | None = None
    damping_rate: float | None = None
    adaptation_rate: float | None = None


@dataclass(frozen=True)
class Gains:
    """Controller gains, with the rates and the loop check that produced them.

    Attributes:
        Lambda: :math:`\\Lambda` [1/s].
        K_D: :math:`K_D` [N·m·s/rad].
        Gamma: :math:`\\Gamma`.
        bandwidth: :math:`\\lambda` used [1/s] (``None``: not from :func:`suggest_gains`).
        damping_rate: :math:`\\kappa` used [1/s].
        adaptation_rate: :math:`\\rho` used [1/s].
        limited: What the loop check lowered, and why (``None``: nothing).
        check: The loop's gain margin along the trajectory with these gains.
    """

    Lambda: FloatArray
    K_D: FloatArray
    Gamma: FloatArray
    bandwidth: float | None = None
    damping_rate: float | None = None
    adaptation_rate: float | None = None
    limited: str | None = None
    check: LoopCheck | None = None

    def settings(self) -> dict[str, Any]:
        """Every gain and what the rule limited, JSON-ready (for ``summary.json``)."""
        check = self.check
        return {
            "Lambda": self.Lambda.tolist(),
            "K_D": self.K_D.tolist(),
            "bandwidth": self.bandwidth,
            "damping_rate": self.damping_rate,
            "adaptation_rate": self.adaptation_rate,
            "limited": self.limited,
            "loop": None if check is None else check.loop,
            "gain_margin": None if check is None else check.margin,
            "gain_margin_required": None if check is None else check.required,
            "gain_margin_time": None if check is None else check.time,
        }


# The rule's knobs, each a documented keyword: grouping them would hide the rule.
def suggest_gains(
    robot: Robot,
    parameterization: Parameterization,
    trajectory: Trajectory,
    *,
    bandwidth: float | None = None,
    damping_rate: float | None = None,
    adaptation_rate: float | None = None,
    duration: float = 10.0,
    samples: int = 200,
    dt: float = 1e-3,
    sampling: Sampling | None = None,
) -> Gains:
    """Gains scaled to ``robot`` along ``trajectory`` (rules in the module docstring).

    Args:
        robot: The controller's model of the arm (nominal inertias).
        parameterization: The regressor the estimate lives in.
        trajectory: The desired motion.
        bandwidth: :math:`\\lambda` [1/s] (default 10).
        damping_rate: :math:`\\kappa` [1/s] (default 200, at most the fastest rate the loop
            allows).
        adaptation_rate: :math:`\\rho` [1/s] (default 5).
        duration: Time span the trajectory is sampled over [s].
        samples: Number of samples.
        dt: The integration step [s] the gains must stay stable with.
        sampling: The controller's sampling (rate, delay, velocity filter), or ``None`` for
            the continuous loop.

    Raises:
        InvalidValueError: A rate, the duration or the step is not positive and finite, the
            arm's mass matrix is singular, or the trajectory excites nothing.

    Warns:
        GainWarning: ``bandwidth`` or ``damping_rate`` was given and leaves the loop less than
            the required gain margin (the rule lowers only its own choices).
    """
    lam = as_positive_float("bandwidth", _or_default("bandwidth", bandwidth))
    rho = as_positive_float("adaptation_rate", _or_default("adaptation_rate", adaptation_rate))
    step = as_positive_float("dt", dt)
    times = np.linspace(0.0, as_positive_float("duration", duration), max(2, samples))
    masses = postures(robot, trajectory, times)
    _check_mass(robot, masses)
    explicit = bandwidth is not None or damping_rate is not None
    kappa, rate_max, limited = _damping_rate(damping_rate, lam, step, sampling, explicit)
    shape = _damping(masses, kappa, rate_max) / kappa
    eye = np.eye(robot.nv)
    check = margin_along(robot, times, masses, kappa * shape, lam * eye, step, sampling)
    if not check.passed and explicit:
        _warn_explicit(check, bandwidth, damping_rate)
    elif not check.passed:
        before = check
        kappa, lam, lowered = limit_for_loop(masses, shape, kappa, lam, step, sampling)
        limited = f"{limited}; then {lowered}" if limited else lowered
        limited += f" ({before.describe()} without)"
        check = margin_along(robot, times, masses, kappa * shape, lam * eye, step, sampling)
    K_D = kappa * shape
    Gamma = _adaptation_gain(robot, parameterization, trajectory, times, K_D, rho)
    return Gains(lam * np.eye(robot.nv), K_D, Gamma, lam, kappa, rho, limited, check)


def _damping_rate(
    damping_rate: float | None,
    lam: float,
    dt: float,
    sampling: Sampling | None,
    explicit: bool,
) -> tuple[float, float, str | None]:
    """:math:`\\kappa`, the fastest mode :math:`r_{max}` allowed, and what lowered :math:`\\kappa`.

    :math:`r_{max} = \\min(1.5\\,\\kappa,\\ 0.5/dt,\\ r_{loop})`; the step caps any
    :math:`\\kappa` at :math:`0.5/dt`, a sampled loop the rule's own (one given explicitly
    is kept there: it is checked and warned about).
    """
    kappa = float(default("damping_rate"))
    if damping_rate is not None:
        kappa = as_positive_float("damping_rate", damping_rate)
    step_rate = 0.5 / dt
    cap, why = step_rate, f"the RK4 step dt = {dt:g} s allows 0.5/dt"
    if sampling is not None and not explicit:
        loop_rate = fastest_rate(lam, dt=dt, sampling=sampling)
        if loop_rate < cap:
            cap = loop_rate
            why = (
                f"the fastest mode {describe_loop(dt, sampling)} carries with a gain margin of"
                f" {GAIN_MARGIN:g}"
            )
    limited = None
    if kappa > cap:
        limited = (
            None if explicit else f"damping_rate κ lowered from {kappa:.4g} to {cap:.4g} 1/s: {why}"
        )
        kappa = cap
    return kappa, min(DAMPING_SPREAD * kappa, cap), limited


def _or_default(name: str, value: float | None) -> float:
    return float(default(name)) if value is None else value


def _check_mass(robot: Robot, masses: list[FloatArray]) -> None:
    """Refuse an arm whose mass matrix is singular somewhere on the trajectory."""
    M_start = masses[0]
    mu_min = min(float(np.linalg.eigvalsh(M)[0]) for M in masses)
    if mu_min > 1e-12 * max(1.0, float(np.max(np.abs(np.diag(M_start))))):
        return
    light = [j.name for j in robot.joints if M_start[j.idx_v, j.idx_v] <= 1e-12]
    where = f" (nothing moves with {', '.join(light)}; a link without <inertial>?)" if light else ""
    raise InvalidValueError(
        "robot", "has a singular mass matrix: every moving joint must carry mass or inertia" + where
    )


def _damping(masses: list[FloatArray], kappa: float, rate_max: float) -> FloatArray:
    """:math:`K_D`: :math:`\\kappa (M(q^*) + \\delta I)` clipped at every posture (module docs)."""
    start = masses[0]
    delta = DAMPING_FLOOR * float(np.max(np.diag(start)))
    K_D = kappa * (start + delta * np.eye(start.shape[0]))
    for M in masses:
        K_D = clip_modes(K_D, M, rate_max)
    return K_D


def clip_modes(K: FloatArray, M: FloatArray, rate_max: float) -> FloatArray:
    """``K`` with every mode of :math:`M^{-1} K` capped at ``rate_max`` [1/s].

    The modes are the generalised eigenvalues :math:`\\Omega` of :math:`(K, M)`:
    :math:`K V = M V \\Omega` with :math:`V^T M V = I`, so :math:`K = M V \\Omega V^T M`, and
    :math:`M V \\min(\\Omega, r_{max}) V^T M` lies below both :math:`K` and
    :math:`r_{max} M` (Loewner order): it lowers :math:`K` only along the modes that are too
    fast, and clipping at later postures keeps every earlier bound.
    """
    import scipy.linalg

    omega, V = scipy.linalg.eigh(K, M)
    if omega[-1] <= rate_max:
        return K
    MV = M @ V
    out = (MV * np.minimum(omega, rate_max)) @ MV.T
    return np.asarray(0.5 * (out + out.T))


def limit_for_loop(
    masses: list[FloatArray],
    shape: FloatArray,
    kappa: float,
    lam: float,
    dt: float,
    sampling: Sampling | None,
) -> tuple[float, float, str]:
    """The largest :math:`\\kappa` that keeps the margin, and what was lowered in words.

    :math:`\\lambda` is lowered too where even a vanishing :math:`\\kappa` does not suffice.
    """
    eye = np.eye(shape.shape[0])

    def passes(k: float, b: float) -> bool:
        return is_stable(masses, k * shape, b * eye, dt=dt, sampling=sampling)

    new_lam = lam
    if not passes(1e-6 * kappa, lam):
        new_lam = _largest(lambda c: passes(1e-6 * kappa, c * lam)) * lam
    new_kappa = _largest(lambda c: passes(c * kappa, new_lam)) * kappa
    if new_kappa <= 0.0 or new_lam <= 0.0:
        raise InvalidValueError(
            "gains", f"no damping rate keeps {describe_loop(dt, sampling)} stable on this arm"
        )
    text = f"damping_rate κ lowered from {kappa:.4g} to {new_kappa:.4g} 1/s"
    if new_lam < lam:
        text += f" and bandwidth λ from {lam:.4g} to {new_lam:.4g} 1/s"
    return new_kappa, new_lam, text


def _largest(passes: Callable[[float], bool]) -> float:
    """The largest factor in (0, 1] for which ``passes`` holds (bisection to 0.1 %)."""
    low, high = 0.0, 1.0
    while high - low > 1e-3 * high:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if passes(middle) else (low, middle)
    return low


def _warn_explicit(check: LoopCheck, bandwidth: float | None, damping_rate: float | None) -> None:
    given = {"bandwidth": bandwidth, "damping_rate": damping_rate}
    chosen = " and ".join(f"{k} = {v:g} 1/s" for k, v in given.items() if v is not None)
    warnings.warn(
        f"with {chosen}, {check.describe()}: the run may diverge; lower the damping rate (or"
        " leave it to the rule, which keeps the margin), or raise the control rate or the"
        " velocity filter's cut-off",
        GainWarning,
        stacklevel=3,
    )


def _adaptation_gain(
    robot: Robot,
    parameterization: Parameterization,
    trajectory: Trajectory,
    times: FloatArray,
    K_D: FloatArray,
    rho: float,
) -> FloatArray:
    """:math:`\\Gamma = \\rho S (S \\bar W_K S + \\epsilon \\lambda_{max} I)^{-1} S`."""
    K_D_inv = np.linalg.inv(K_D)
    points = [trajectory(float(t)) for t in times]
    stack = regressor_stack(
        robot,
        parameterization,
        [p.q for p in points],
        [p.qdot for p in points],
        [p.qddot for p in points],
    )
    span = float(times[-1] - times[0])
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
    return np.asarray(0.5 * (Gamma + Gamma.T))
