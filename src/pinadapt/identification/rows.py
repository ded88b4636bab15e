r"""The equations of the fit: filtered regressor rows and torques at the kept samples.

For each segment (:mod:`~pinadapt.identification.signals`), two formulations
(:mod:`~pinadapt.identification.model`):

- ``"momentum"`` (default): :math:`F[\tau] = \tfrac{d}{dt}F[Y_p]\,\theta + F[Y_r]\,\theta`,
  the regressors evaluated at the filtered positions and velocities along the whole segment,
  filtered again by the same zero-phase filter :math:`F` and differentiated on the grid;
  no acceleration is formed.
- ``"acceleration"``: :math:`F[\tau] = Y(q_f, \dot q_f, \ddot q_f)\,\theta` with
  :math:`\ddot q_f` the derivative of the filtered velocity.

Both agree on clean data. Rows are kept at the segment's decimation, inside its edges.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray
from ..exceptions import UnknownNameError
from .model import IdentificationModel
from .signals import Segment, derivative, lowpass

#: The formulations of the fit.
FORMULATIONS = ("momentum", "acceleration")
#: Samples whose regressors are evaluated at once when only products are needed.
_CHUNK = 4096
#: Columns filtered at once (bounds the filter's working memory).
_COLUMNS = 64


@dataclass(frozen=True)
class Rows:
    """The equations :math:`y_k = A_k \\theta` of a fit.

    Attributes:
        A: Rows, ``samples x joints x parameters``.
        y: Filtered torques [N·m, N], ``samples x joints``.
        weights: The time each sample stands for [s].
    """

    A: FloatArray
    y: FloatArray
    weights: FloatArray


def check_formulation(formulation: str) -> str:
    """``formulation`` if known.

    Raises:
        UnknownNameError: It is not one of :data:`FORMULATIONS`.
    """
    if formulation not in FORMULATIONS:
        raise UnknownNameError("formulation", str(formulation), FORMULATIONS)
    return formulation


def build_rows(
    model: IdentificationModel, segments: Sequence[Segment], formulation: str, cutoff: float
) -> Rows:
    """The rows of every segment, stacked."""
    parts = [_segment_rows(model, s, formulation, cutoff) for s in segments]
    return Rows(
        A=np.concatenate([p[0] for p in parts]),
        y=np.concatenate([p[1] for p in parts]),
        weights=np.concatenate([p[2] for p in parts]),
    )


def coulomb_columns(
    segments: Sequence[Segment],
    joint: int,
    smoothing: FloatArray,
    formulation: str,
    cutoff: float,
) -> FloatArray:
    """The Coulomb columns :math:`\\tanh(\\dot q_j / v_s)` of ``joint`` at the kept samples.

    One column per trial smoothing velocity (``samples x len(smoothing)``), filtered as the
    rows are (``"momentum"``).
    """
    parts = []
    for segment in segments:
        signals = np.tanh(segment.qdot[:, joint, None] / np.asarray(smoothing)[None, :])
        if formulation == "acceleration":
            parts.append(signals[segment.kept])
        else:
            parts.append(_filter_columns(signals, cutoff, segment, False))
    return np.concatenate(parts)


def _segment_rows(
    model: IdentificationModel, segment: Segment, formulation: str, cutoff: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    kept = segment.kept
    b = model.n_base
    if formulation == "acceleration":
        rigid = model.rigid_rows(segment.q[kept], segment.qdot[kept], segment.qddot[kept])
    else:
        Y_p, Y_r = model.rigid_momentum_rows(segment.q, segment.qdot)
        rigid = _filter_columns(Y_p, cutoff, segment, differentiate=True)
        rigid += _filter_columns(Y_r, cutoff, segment, differentiate=False)
    A = np.zeros((rigid.shape[0], model.nv, len(model.names)))
    A[:, :, :b] = rigid
    terms = _term_part(model, segment, formulation, cutoff)
    for k, (_, j) in enumerate(model.terms):
        A[:, j, b + k] = terms[:, k]
    y = segment.tau[kept]
    weights = np.full(y.shape[0], segment.step * segment.decimation)
    return A, y, weights


def _term_part(
    model: IdentificationModel, segment: Segment, formulation: str, cutoff: float
) -> FloatArray:
    kept = segment.kept
    count = len(range(*kept.indices(segment.t.size)))
    if not model.terms:
        return np.zeros((count, 0))
    if formulation == "acceleration":
        signals = model.term_signals(segment.qdot[kept], segment.qddot[kept])
        return np.column_stack(signals)
    pairs = model.momentum_term_signals(segment.qdot)
    momentum = _filter_columns(np.column_stack([p for p, _ in pairs]), cutoff, segment, True)
    rest = _filter_columns(np.column_stack([r for _, r in pairs]), cutoff, segment, False)
    return np.asarray(momentum + rest)


def _filter_columns(
    values: FloatArray, cutoff: float, segment: Segment, differentiate: bool
) -> FloatArray:
    """``values`` (samples along axis 0) filtered (and differentiated), at the kept samples."""
    shape = values.shape
    flat = values.reshape(shape[0], -1)
    kept = segment.kept
    out = np.zeros((len(range(*kept.indices(shape[0]))), flat.shape[1]))
    active = np.flatnonzero(np.any(flat != 0.0, axis=0))  # a regressor is sparse: skip zeros
    for start in range(0, active.size, _COLUMNS):
        columns = active[start : start + _COLUMNS]
        filtered = lowpass(flat[:, columns], cutoff, segment.step)
        if differentiate:
            filtered = derivative(filtered, segment.step)
        out[:, columns] = filtered[kept]
    return out.reshape(out.shape[0], *shape[1:])


# --------------------------------------------------------------------------- predictions
def torque_on_grid(model: IdentificationModel, theta: FloatArray, segment: Segment) -> FloatArray:
    """The model's torque at the grid samples, from the filtered signals (acceleration path)."""
    return model.torque(theta, segment.q, segment.qdot, segment.qddot)


def filtered_prediction(
    model: IdentificationModel,
    theta: FloatArray,
    segment: Segment,
    formulation: str,
    cutoff: float,
) -> FloatArray:
    """The model's torque through the zero-phase filter, at every grid sample.

    With ``"momentum"``, :math:`\\tfrac{d}{dt}F[Y_p\\theta] + F[Y_r\\theta]` (no
    acceleration); with ``"acceleration"``, :math:`F[Y(q_f, \\dot q_f, \\ddot q_f)\\theta]`.
    """
    step = segment.step
    if formulation == "acceleration":
        return lowpass(torque_on_grid(model, theta, segment), cutoff, step)
    b = model.n_base
    momentum = np.empty(segment.q.shape)
    rest = np.empty(segment.q.shape)
    for start in range(0, segment.t.size, _CHUNK):
        cut = slice(start, start + _CHUNK)
        Y_p, Y_r = model.rigid_momentum_rows(segment.q[cut], segment.qdot[cut])
        momentum[cut], rest[cut] = Y_p @ theta[:b], Y_r @ theta[:b]
    pairs = model.momentum_term_signals(segment.qdot)
    for k, ((_, j), (p, r)) in enumerate(zip(model.terms, pairs, strict=True)):
        momentum[:, j] += p * theta[b + k]
        rest[:, j] += r * theta[b + k]
    return derivative(lowpass(momentum, cutoff, step), step) + lowpass(rest, cutoff, step)
