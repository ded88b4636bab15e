r"""The composite law's prediction-error estimator, run along a recorded log.

The adaptation law of :class:`~pinadapt.control.adaptation.Composite` (J.-J. E. Slotine and
W. Li, "Composite adaptive control of robot manipulators", Automatica 25(4), 1989) without
its tracking term, which a log has no reference for: with the first-order filter
:math:`W = \lambda_f/(\mathrm s + \lambda_f)` (the law's ``filter_rate`` over its
``filter_order``),

.. math::
   Y_f = \lambda_f (Y_p - W[Y_p]) + W[Y_r], \qquad \tau_f = W[\tau], \qquad
   \dot{\hat\theta} = -\kappa P Y_f^T (Y_f\hat\theta - \tau_f),

   \dot R = -\lambda(t) R + \kappa Y_f^T Y_f, \quad P = R^{-1}, \quad
   \lambda(t) = \lambda_0 (1 - \|P\|/k_0),

least squares with bounded-gain forgetting (Slotine and Li, *Applied Nonlinear Control*,
1991, §8.7), on the regressors of the identification model (friction, offset and armature
included). :math:`W[Y_p]` starts at :math:`Y_p(0)` and the other filters at zero, so
:math:`\tau_f = Y_f\theta` holds exactly from the first sample.

Along the log's uniform grid (step :math:`h`), the filters are discretised by the trapezoid
(bilinear) rule, which keeps :math:`\tau_f = Y_f\theta` to second order in :math:`h` (a
first-order rule would bias it by about :math:`\lambda_f h/2`), :math:`R` by an Euler step,
and :math:`\hat\theta` implicitly,
:math:`(R_{k+1} + h\kappa Y_f^TY_f)\,\hat\theta_{k+1} = R_{k+1}\hat\theta_k
+ h\kappa Y_f^T\tau_f`, which is unconditionally stable for any :math:`\kappa\|P\|h` (an
explicit step is not once the gain grows). :math:`\|P\| = 1/\lambda_{min}(R)` is refreshed
every :data:`REFRESH` steps. The positions and velocities are the zero-phase filtered ones of
the batch identification; each segment restarts the filters and keeps
:math:`\hat\theta` and :math:`R`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import FloatArray
from ..control.adaptation.composite import Composite
from .log import Log, combine
from .model import IdentificationModel
from .result import Identification
from .signals import Segment, segments

#: Steps between two evaluations of :math:`\|P\|` (for the forgetting factor).
REFRESH = 10
#: Forgetting rate :math:`\lambda_0` [1/s] by default: a memory of about 20 s.
DEFAULT_FORGETTING = 0.05
#: :math:`\kappa` by default.
DEFAULT_KAPPA = 1.0
#: :math:`P(0) = ` this :math:`\times\ \mathrm{diag}(s^2)/\kappa` (a prior weaker than any data).
INITIAL_GAIN = 1e6
#: Samples whose regressors are evaluated at once.
_CHUNK = 2048


@dataclass(frozen=True)
class OnlineEstimate:
    """The estimate of the composite law along a log.

    Attributes:
        t: Times of the recorded estimates [s] (the log's time; segments back to back).
        theta: The estimates, ``records x parameters``.
        names: The parameters' names.
        settings: The law's settings.
    """

    t: FloatArray
    theta: FloatArray
    names: tuple[str, ...]
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def final(self) -> FloatArray:
        """The last estimate."""
        return np.asarray(self.theta[-1])


def default_law(identification: Identification) -> Composite:
    """A composite law for ``identification``'s model: :math:`P(0)` from the parameters' sizes."""
    sizes = identification.assessment.scales
    return Composite(
        np.diag(INITIAL_GAIN * sizes**2 / DEFAULT_KAPPA),
        kappa=DEFAULT_KAPPA,
        least_squares=True,
        forgetting=DEFAULT_FORGETTING,
        filter_order=1,
    )


def online(
    identification: Identification,
    logs: Log | Sequence[Log],
    *,
    law: Composite | None = None,
    theta0: FloatArray | None = None,
    record_step: float = 0.01,
) -> OnlineEstimate:
    """Run the composite law's estimator along ``logs`` (module docstring).

    Args:
        identification: A batch identification: its model, filter and sizes.
        logs: The log(s), combined.
        law: The law (its ``kappa``, ``filter_rate``, ``forgetting``, ``max_gain`` and
            :math:`\\Gamma = P(0)`); default :func:`default_law`. The log's velocities are
            zero-phase filtered already, so the estimator runs one first-order stage: a law
            of ``filter_order`` :math:`K` runs at its :math:`\\lambda_f / K` (about the lag of
            its :math:`K` stages: ``Composite(Gamma)`` runs at 15 1/s, as it did at one stage).
        theta0: The starting estimate; default the URDF's.
        record_step: Time between recorded estimates [s].
    """
    model = identification.model
    law = law if law is not None else default_law(identification)
    law.bind(model)
    log = combine([logs] if isinstance(logs, Log) else list(logs))
    theta = model.true_parameters(model.robot) if theta0 is None else np.array(theta0, float)
    R = np.asarray(np.linalg.inv(law.Gamma), dtype=float)
    times: list[float] = []
    records: list[FloatArray] = []
    offset = 0.0
    for segment in segments(log, identification.cutoff):
        theta, R = _run_segment(model, law, segment, theta, R, record_step, offset, times, records)
        offset += float(segment.t[-1] - segment.t[0])
    settings = {k: getattr(law, k) for k in ("kappa", "forgetting", "max_gain")}
    settings["filter_rate"] = law.monitor_rate  # the first-order stage's λ_f / K
    return OnlineEstimate(np.array(times), np.array(records), tuple(model.names), settings)


def _run_segment(
    model: IdentificationModel,
    law: Composite,
    segment: Segment,
    theta: FloatArray,
    R: FloatArray,
    record_step: float,
    offset: float,
    times: list[float],
    records: list[FloatArray],
) -> tuple[FloatArray, FloatArray]:
    h, lam, kappa = segment.step, law.monitor_rate, law.kappa  # one stage at λ_f / K
    keep, gain = (
        (1.0 - 0.5 * lam * h) / (1.0 + 0.5 * lam * h),
        0.5 * lam * h / (1.0 + 0.5 * lam * h),
    )
    forgetting, max_gain = law.forgetting, float(law.max_gain or np.inf)
    every = max(1, round(record_step / h))
    state: list[FloatArray] = []  # W[Y_p], W[Y_r], W[tau] and the inputs of the last step
    rate = forgetting
    for start in range(0, segment.t.size, _CHUNK):
        Y_p, Y_r = _regressors(model, segment, slice(start, start + _CHUNK))
        for k in range(Y_p.shape[0]):
            step = start + k
            inputs = [Y_p[k], Y_r[k], segment.tau[step]]
            if not state:
                state = [Y_p[k].copy(), np.zeros_like(Y_r[k]), np.zeros(model.nv), *inputs]
            else:
                for i in range(3):
                    state[i] = keep * state[i] + gain * (inputs[i] + state[3 + i])
                    state[3 + i] = inputs[i]
            filt_p, filt_r, tau_f = state[:3]
            Y_f = lam * (Y_p[k] - filt_p) + filt_r
            if step % REFRESH == 0:
                norm = 1.0 / max(float(np.linalg.eigvalsh(R)[0]), 1e-300)
                rate = forgetting * max(0.0, 1.0 - norm / max_gain)
            information = kappa * (Y_f.T @ Y_f)
            R = R + h * (information - rate * R)
            theta = np.linalg.solve(R + h * information, R @ theta + h * kappa * (Y_f.T @ tau_f))
            if step % every == 0:
                times.append(offset + float(segment.t[step] - segment.t[0]))
                records.append(theta.copy())
    return theta, 0.5 * (R + R.T)


def _regressors(
    model: IdentificationModel, segment: Segment, cut: slice
) -> tuple[FloatArray, FloatArray]:
    """:math:`(Y_p, Y_r)` of the full model at the samples ``cut``, ``samples x nv x p``."""
    q, qdot = segment.q[cut], segment.qdot[cut]
    rigid_p, rigid_r = model.rigid_momentum_rows(q, qdot)
    shape = (q.shape[0], model.nv, len(model.names))
    Y_p, Y_r = np.zeros(shape), np.zeros(shape)
    b = model.n_base
    Y_p[:, :, :b], Y_r[:, :, :b] = rigid_p, rigid_r
    for k, ((_, j), (p, r)) in enumerate(
        zip(model.terms, model.momentum_term_signals(qdot), strict=True)
    ):
        Y_p[:, j, b + k], Y_r[:, j, b + k] = p, r
    return Y_p, Y_r
