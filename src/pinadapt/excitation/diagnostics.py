r"""Which base parameters a motion excites: the information matrix, its spectrum and windows.

Tracking does not imply :math:`\hat\theta \to \theta` (persistent excitation: K. S.
Narendra and A. M. Annaswamy, *Stable Adaptive Systems*, 1989, ch. 6): estimates
converge only along the directions the motion excites, those where
:math:`W = \int Y_b^T Y_b\, dt` is large. This module measures that, from a desired trajectory
before a run (:func:`trajectory_excitation`) or from the logged motion after it
(:func:`result_excitation`, with :math:`\ddot q` from the logged velocities).

**The criterion ("excited"), scale-aware.** With :math:`\sigma_j` the size of each parameter
(:func:`~pinadapt.control.information.parameter_scales`: its nominal magnitude plus 1 % of
the largest nominal parameter of its unit) and :math:`\bar\tau_i^2` the mean square of joint
:math:`i`'s nominal torque along the motion (floored at :math:`10^{-4}` of the largest), the
*normalised* information

.. math:: \bar W = \frac{1}{T} S \left(\int_0^T Y^T P\, Y\, dt\right) S,\qquad
   S = \mathrm{diag}(\sigma),\quad P = \mathrm{diag}(1/\bar\tau_i^2),

is unit-free: for a unit vector :math:`u`, :math:`u^T \bar W u` is the mean-square torque
change a 100 % error of the parameters along :math:`u` causes, summed over the joints, each
relative to that joint's own torques (so wrist parameters are judged against wrist torques).
A direction (eigenvector of :math:`\bar W`) is **excited** when its eigenvalue is at least
``threshold`` (default :math:`10^{-4}`: a 100 % error changes the torques by at least 1 % of
their RMS). A base parameter :math:`j` is excited when
:math:`1/(\bar W^{-1})_{jj} \ge` ``threshold``: the torque change its own 100 % error causes
after all the others have compensated for it as well as they can. An unexcited parameter is
*weak* when even :math:`\bar W_{jj}` (the change with every other parameter known) is below
the threshold: the motion barely moves it at all, and only a faster or larger motion can help;
the others are *confounded*: the motion moves them, but only together with other parameters,
which a richer motion (longer, more harmonics) can tell apart. The condition number is
:math:`\sqrt{\lambda_{max}/\lambda_{min}}` of :math:`\bar W`, that of the scaled stacked
regressor, the quantity :func:`~pinadapt.excitation.design.excite` minimises.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import FloatArray, as_positive_float
from ..control.information import information, parameter_scales, regressor_stack, sample_weights
from ..control.parameterization import BaseParameterization, Parameterization
from ..control.trajectory import Trajectory
from ..exceptions import InvalidValueError
from ..model.base_parameters import short_name
from ..model.robot import Robot

#: Normalised eigenvalue below which a direction counts as unexcited (see the module docstring).
DEFAULT_THRESHOLD = 1e-4
#: Joints whose nominal torques are this small relative to the largest get this floor.
_TORQUE_FLOOR = 1e-4
#: Share of an eigenvector's squared norm that the names listed for it make up.
_DOMINANT_SHARE = 0.8


@dataclass(frozen=True)
class Direction:
    """One eigen-direction of the normalised information matrix.

    Attributes:
        eigenvalue: Its normalised eigenvalue (see the module docstring).
        excited: Whether it reaches the threshold.
        names: The parameters that dominate it (largest components first, making up 80 %).
        shares: Their shares of the direction's squared norm.
    """

    eigenvalue: float
    excited: bool
    names: tuple[str, ...]
    shares: tuple[float, ...]


@dataclass(frozen=True)
class Excitation:
    """What a motion excites (criterion in the module docstring).

    Attributes:
        names: The parameters' names.
        duration: Length of the motion [s].
        information: :math:`W = \\int Y^T Y dt` [N²·m²·s per parameter unit²].
        scales: :math:`\\sigma_j` [parameter units].
        torque_rms: :math:`\\bar\\tau_i` per joint [N·m, N].
        normalized: :math:`\\bar W` (unit-free).
        eigenvalues: Its eigenvalues, ascending.
        sensitivities: :math:`1/(\\bar W^{-1})_{jj}` per parameter.
        threshold: The criterion's threshold.
        window_s: Length of the sliding windows [s].
        window_starts: Start time of each window [s].
        window_eigenvalues: Smallest normalised eigenvalue in each window.
        directions: The eigen-directions, weakest first.
    """

    names: tuple[str, ...]
    duration: float
    information: FloatArray = field(repr=False)
    scales: FloatArray = field(repr=False)
    torque_rms: FloatArray
    normalized: FloatArray = field(repr=False)
    eigenvalues: FloatArray
    sensitivities: FloatArray
    threshold: float
    window_s: float
    window_starts: FloatArray = field(repr=False)
    window_eigenvalues: FloatArray = field(repr=False)
    directions: tuple[Direction, ...] = field(repr=False)

    @property
    def condition_number(self) -> float:
        """:math:`\\sqrt{\\lambda_{max}/\\lambda_{min}}` of :math:`\\bar W` (inf if singular)."""
        low, high = float(self.eigenvalues[0]), float(self.eigenvalues[-1])
        return float(np.sqrt(high / low)) if low > 0 else float("inf")

    @property
    def min_eigenvalue(self) -> float:
        """Smallest normalised eigenvalue over the whole motion."""
        return float(self.eigenvalues[0])

    @property
    def min_window_eigenvalue(self) -> float:
        """Smallest normalised eigenvalue over any window (persistent excitation's α)."""
        return float(np.min(self.window_eigenvalues))

    @property
    def excited(self) -> tuple[bool, ...]:
        """Per parameter, whether the motion excites it."""
        return tuple(bool(s >= self.threshold) for s in self.sensitivities)

    @property
    def unexcited(self) -> tuple[str, ...]:
        """Names of the parameters the motion leaves unexcited."""
        return tuple(n for n, ok in zip(self.names, self.excited, strict=True) if not ok)

    def as_dict(self) -> dict[str, Any]:
        """The ``excitation`` entry of ``summary.json``."""
        return {
            "condition_number": _finite_or_none(self.condition_number),
            "min_eigenvalue": self.min_eigenvalue,
            "window_s": self.window_s,
            "min_window_eigenvalue": self.min_window_eigenvalue,
            "unexcited": list(self.unexcited),
            "threshold": self.threshold,
        }

    @property
    def weak(self) -> tuple[str, ...]:
        """Unexcited parameters the motion barely moves even on their own (module docstring)."""
        alone = np.diag(self.normalized)
        return tuple(
            n for n, ok, w in zip(self.names, self.excited, alone, strict=True)
            if not ok and w < self.threshold
        )  # fmt: skip

    def warning(self, *, designed: bool = False) -> str | None:
        """One line naming the unexcited parameters, or ``None`` when all are excited.

        Args:
            designed: The motion is already a designed one (``pinadapt excite``): advise what
                helps a design (:meth:`design_advice`) instead of designing one.
        """
        missing = self.unexcited
        if not missing:
            return None
        advice = (
            self.design_advice() if designed else "design an exciting motion with 'pinadapt excite'"
        )
        return (
            f"the motion leaves {len(missing)} of {len(self.names)} base parameters unexcited"
            f" ({_listed(missing)}): their estimates need not converge; {advice}"
        )

    def design_advice(self) -> str:
        """What can excite the unexcited parameters of a designed motion, by kind.

        Weak parameters need a faster motion (the design keeps to ``--velocity-scale`` of the
        URDF's velocity limits and ``--max-velocity``); whether any motion within the arm's
        limits excites them cannot be told from this motion (accelerations are unbounded
        unless ``--max-acceleration`` is given). Confounded ones need a richer motion.
        """
        weak = self.weak
        confounded = tuple(n for n in self.unexcited if n not in weak)
        parts = []
        if weak:
            parts.append(
                f"{_count(weak, 'is', 'are')} weak even on {_its(weak)} own ({_listed(weak)}):"
                " a faster motion helps most (raise --velocity-scale, at most 1, and"
                " --max-velocity); whether any motion within the URDF's limits excites"
                f" {_them(weak)} cannot be told from this one"
            )
        if confounded:
            parts.append(
                f"{_count(confounded, 'moves', 'move')} only together with others"
                f" ({_listed(confounded)}): a longer --duration or more --harmonics can tell"
                f" {_them(confounded)} apart"
            )
        return "; ".join(parts)

    def report(self) -> str:
        """A readable multi-line report: the numbers, then each direction and parameter."""
        windows = f"smallest in {self.window_s:g} s windows"
        lines = [
            f"{'condition number':26s}{self.condition_number:.4g}",
            f"{'smallest eigenvalue':26s}{self.min_eigenvalue:.3g} (threshold {self.threshold:g})",
            f"{windows:26s}{self.min_window_eigenvalue:.3g}",
            f"{'unexcited parameters':26s}{len(self.unexcited)} of {len(self.names)}",
            "directions (weakest first): eigenvalue, excited, dominated by",
        ]
        for d in self.directions:
            parts = ", ".join(
                f"{short_name(n)} {s:.0%}" for n, s in zip(d.names, d.shares, strict=True)
            )
            lines.append(f"  {d.eigenvalue:10.3g}  {'yes' if d.excited else 'NO '}  {parts}")
        lines.append("parameters: sensitivity, excited")
        for name, value, ok in zip(self.names, self.sensitivities, self.excited, strict=True):
            lines.append(f"  {value:10.3g}  {'yes' if ok else 'NO '}  {name}")
        return "\n".join(lines)


def motion_excitation(
    robot: Robot,
    t: FloatArray,
    q: FloatArray,
    qdot: FloatArray,
    qddot: FloatArray,
    *,
    parameterization: Parameterization | None = None,
    nominal: FloatArray | None = None,
    window_s: float | None = None,
    threshold: float = DEFAULT_THRESHOLD,
) -> Excitation:
    """The excitation of a sampled motion (see the module docstring).

    Args:
        robot: The arm (the controller's model).
        t: Sample times [s], increasing.
        q: Joint coordinates [rad, m], ``samples x nv``.
        qdot: Velocities.
        qddot: Accelerations.
        parameterization: The regressor; default the base regressor of ``robot``.
        nominal: :math:`\\theta_0` for the scales; default the parameters of ``robot``.
        window_s: Sliding-window length [s]; default a fifth of the motion.
        threshold: Normalised eigenvalue an excited direction reaches.
    """
    param = parameterization if parameterization is not None else BaseParameterization(robot)
    theta0 = param.true_parameters(robot) if nominal is None else np.asarray(nominal, float)
    level = as_positive_float("threshold", threshold)
    times = np.asarray(t, dtype=float)
    weights = sample_weights(times)
    stack = regressor_stack(robot, param, q, qdot, qddot)
    duration = float(times[-1] - times[0])
    W = information(stack, weights)
    scales = parameter_scales(robot, theta0, param.names)
    torques = stack @ theta0
    mean_square = weights @ torques**2 / duration
    top = float(np.max(mean_square))
    reference = np.maximum(mean_square, _TORQUE_FLOOR * top) if top > 0 else np.ones(robot.nv)
    joint_weight = np.diag(1.0 / reference)
    normalized = _normalize(information(stack, weights, joint_weight), scales, duration)
    values, vectors = np.linalg.eigh(normalized)
    values = np.maximum(values, 0.0)
    inverse_diag = np.sum(vectors**2 / np.maximum(values, 1e-300)[None, :], axis=1)
    window = 0.2 * duration if window_s is None else as_positive_float("window_s", window_s)
    if window > duration:
        raise InvalidValueError("window_s", f"must be <= the motion's {duration:g} s")
    starts, window_values = _windows(times, weights, stack, scales, joint_weight, window)
    directions = tuple(
        direction_of(float(values[k]), vectors[:, k], param.names, level)
        for k in range(values.size)
    )
    return Excitation(
        names=tuple(param.names),
        duration=duration,
        information=W,
        scales=scales,
        torque_rms=np.sqrt(reference),
        normalized=normalized,
        eigenvalues=values,
        sensitivities=1.0 / inverse_diag,
        threshold=level,
        window_s=window,
        window_starts=starts,
        window_eigenvalues=window_values,
        directions=directions,
    )


def trajectory_excitation(
    robot: Robot,
    trajectory: Trajectory,
    duration: float,
    *,
    sample_dt: float = 0.01,
    **options: Any,
) -> Excitation:
    """The excitation of a desired trajectory over ``[0, duration]`` (before running it).

    Args:
        robot: The arm.
        trajectory: The desired motion.
        duration: Length [s].
        sample_dt: Sampling step [s].
        **options: As for :func:`motion_excitation`.
    """
    span = as_positive_float("duration", duration)
    step = as_positive_float("sample_dt", sample_dt)
    times = np.linspace(0.0, span, max(3, round(span / step) + 1))
    points = [trajectory(float(t)) for t in times]
    q, qdot, qddot = (np.array([getattr(p, f) for p in points]) for f in ("q", "qdot", "qddot"))
    return motion_excitation(robot, times, q, qdot, qddot, **options)


def result_excitation(robot: Robot, result: Any, **options: Any) -> Excitation:
    """The excitation of a finished run's actual motion (its logged ``t, q, qdot``).

    The acceleration is the logged velocity's derivative (second-order finite differences).
    """
    t = np.asarray(result.t, dtype=float)
    if t.size < 3:
        raise InvalidValueError("result", "has fewer than 3 logged rows")
    qdot = np.asarray(result.qdot, dtype=float)
    qddot = np.gradient(qdot, t, axis=0, edge_order=2)
    return motion_excitation(robot, t, np.asarray(result.q, float), qdot, qddot, **options)


def _normalize(W: FloatArray, scales: FloatArray, by: float) -> FloatArray:
    out = (scales[:, None] * W * scales[None, :]) / by
    return 0.5 * (out + out.T)


def _windows(
    times: FloatArray,
    weights: FloatArray,
    stack: FloatArray,
    scales: FloatArray,
    joint_weight: FloatArray,
    window: float,
) -> tuple[FloatArray, FloatArray]:
    """Smallest normalised eigenvalue of :math:`\\bar W` over windows sliding by a quarter."""
    last = times[-1] - window
    starts = np.arange(times[0], last + 1e-9 * window, 0.25 * window)
    lows = np.empty(starts.size)
    for i, start in enumerate(starts):
        inside = (times >= start - 1e-12) & (times <= start + window + 1e-12)
        local = sample_weights(times[inside]) if np.count_nonzero(inside) >= 2 else weights[inside]
        W = information(stack[inside], local, joint_weight)
        lows[i] = max(float(np.linalg.eigvalsh(_normalize(W, scales, window))[0]), 0.0)
    return starts, lows


def direction_of(
    value: float, vector: FloatArray, names: tuple[str, ...], level: float
) -> Direction:
    """The eigen-direction ``vector`` (eigenvalue ``value``): its up to three leading parameters."""
    share = vector**2 / float(np.sum(vector**2))
    order = np.argsort(share)[::-1]
    cumulative = np.cumsum(share[order])
    count = int(np.searchsorted(cumulative, _DOMINANT_SHARE) + 1)
    picked = order[: min(count, 3)]
    return Direction(
        eigenvalue=value,
        excited=value >= level,
        names=tuple(names[i] for i in picked),
        shares=tuple(float(share[i]) for i in picked),
    )


def _listed(names: tuple[str, ...], shown: int = 4) -> str:
    """The first ``shown`` names, short, and how many more."""
    more = f" and {len(names) - shown} more" if len(names) > shown else ""
    return ", ".join(short_name(n) for n in names[:shown]) + more


def _count(names: tuple[str, ...], one: str, many: str) -> str:
    """``1 is`` / ``5 are``: the number of ``names`` with its verb."""
    return f"{len(names)} {one if len(names) == 1 else many}"


def _its(names: tuple[str, ...]) -> str:
    return "its" if len(names) == 1 else "their"


def _them(names: tuple[str, ...]) -> str:
    return "it" if len(names) == 1 else "them"


def _finite_or_none(value: float) -> float | None:
    return value if np.isfinite(value) else None
