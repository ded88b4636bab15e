r"""What the data identified: the excitation of the fitted rows, and poorly identified parameters.

The criterion is the one of :mod:`pinadapt.excitation.diagnostics`, applied to the rows the
fit used: with :math:`s_j` each parameter's size, :math:`\bar\tau_i` the RMS of joint
:math:`i`'s filtered torque and :math:`w_k` the time each kept sample stands for,

.. math:: \bar W = \frac{1}{T} S \Bigl(\sum_k w_k A_k^T P A_k\Bigr) S, \qquad
   P = \mathrm{diag}(1/\bar\tau_i^2),

and a parameter is *excited* when :math:`1/(\bar W^{-1})_{jj}` reaches the threshold: its
own 100 % error, after all the other parameters (friction and the other terms included)
have compensated for it as well as they can, changes the torques by at least 1 % of their
RMS. The base parameters' sizes are those of
:func:`~pinadapt.control.information.parameter_scales` (the URDF's value plus 1 % of the
largest parameter of the same unit); a friction, offset or armature term has no prior, so its
size is its estimate's magnitude plus the value whose torque is 10 % of its joint's torque
RMS (so that a term the data sees on its own, even one that is zero, is excited). The
excited *directions* of the base parameters are the eigenvectors of the Schur complement of
:math:`\bar W` on them (the information left once the other terms are fitted too).

A parameter is **poorly identified** when it is not excited, or when its standard deviation
exceeds :data:`POOR_SIGMA` of its size: the data, or its noise, leaves it open.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray
from ..control.information import parameter_scales
from ..excitation.diagnostics import DEFAULT_THRESHOLD, Excitation, direction_of
from .model import IdentificationModel

#: A parameter whose standard deviation exceeds this share of its size is poorly identified.
POOR_SIGMA = 0.1
#: Joints whose torque RMS is this small relative to the largest get this floor.
_TORQUE_FLOOR = 1e-4
#: Share of a joint's torque RMS that a nominally-zero term's size changes it by.
_TERM_FLOOR = 0.1


@dataclass(frozen=True)
class Assessment:
    """The excitation of the fitted data (module docstring).

    Attributes:
        excitation: Of the base parameters (the Schur complement), as the excitation
            diagnostics report it.
        names: Every parameter's name.
        scales: Every parameter's size :math:`s_j`.
        sensitivities: :math:`1/(\\bar W^{-1})_{jj}` of every parameter.
        threshold: The criterion's threshold.
    """

    excitation: Excitation
    names: tuple[str, ...]
    scales: FloatArray
    sensitivities: FloatArray
    threshold: float

    @property
    def excited(self) -> tuple[bool, ...]:
        """Per parameter, whether the data excites it."""
        return tuple(bool(s >= self.threshold) for s in self.sensitivities)

    def poorly_identified(self, sigma: FloatArray) -> tuple[str, ...]:
        """Names of the parameters that are unexcited or whose deviation is large."""
        loose = sigma > POOR_SIGMA * self.scales
        return tuple(
            name
            for name, ok, wide in zip(self.names, self.excited, loose, strict=True)
            if not ok or wide
        )


def assess(
    model: IdentificationModel,
    A: FloatArray,
    y: FloatArray,
    weights: FloatArray,
    theta: FloatArray,
    *,
    threshold: float = DEFAULT_THRESHOLD,
) -> Assessment:
    """The excitation of rows ``A`` (``samples x joints x p``) with torques ``y``.

    Args:
        model: The identification model.
        A: The fitted rows.
        y: The filtered torques they fit.
        weights: Time each sample stands for [s].
        theta: The estimate (sizes of the terms that have no prior).
        threshold: Normalised eigenvalue an excited direction reaches.
    """
    duration = float(np.sum(weights))
    reference = _torque_mean_square(y, weights)
    scales = parameter_sizes(model, A, y, weights, theta)
    root = np.sqrt(weights)[:, None, None]
    rows = (A * root).reshape(-1, A.shape[2])
    scaled = (A * root / np.sqrt(reference)[None, :, None]).reshape(-1, A.shape[2]) * scales
    normalized = scaled.T @ scaled / duration
    eigenvalues, eigenvectors = np.linalg.eigh(normalized)
    inverse_diag = np.sum(eigenvectors**2 / np.maximum(eigenvalues, 1e-300)[None, :], axis=1)
    sensitivities = 1.0 / inverse_diag
    b = model.n_base
    schur = _schur(normalized, b)
    values, vectors = np.linalg.eigh(schur)
    values = np.maximum(values, 0.0)
    names = tuple(model.base.names)
    excitation = Excitation(
        names=names,
        duration=duration,
        information=_schur(rows.T @ rows, b),
        scales=scales[:b],
        torque_rms=np.sqrt(reference),
        normalized=schur,
        eigenvalues=values,
        sensitivities=sensitivities[:b],
        threshold=threshold,
        window_s=duration,
        window_starts=np.zeros(1),
        window_eigenvalues=values[:1].copy(),
        directions=tuple(
            direction_of(float(values[k]), vectors[:, k], names, threshold)
            for k in range(values.size)
        ),
    )
    return Assessment(excitation, tuple(model.names), scales, sensitivities, threshold)


def _schur(matrix: FloatArray, b: int) -> FloatArray:
    """The Schur complement of ``matrix`` on its first ``b`` rows and columns."""
    if matrix.shape[0] == b:
        return 0.5 * (matrix + matrix.T)
    inner = np.linalg.pinv(matrix[b:, b:], rcond=1e-14, hermitian=True)
    out = matrix[:b, :b] - matrix[:b, b:] @ inner @ matrix[b:, :b]
    return 0.5 * (out + out.T)


def _torque_mean_square(y: FloatArray, weights: FloatArray) -> FloatArray:
    """:math:`\bar\tau_i^2` per joint, floored at :data:`_TORQUE_FLOOR` of the largest."""
    mean_square = weights @ y**2 / float(np.sum(weights))
    top = float(np.max(mean_square))
    return np.maximum(mean_square, _TORQUE_FLOOR * top) if top > 0 else np.ones(y.shape[1])


def parameter_sizes(
    model: IdentificationModel,
    A: FloatArray,
    y: FloatArray,
    weights: FloatArray,
    theta: FloatArray,
) -> FloatArray:
    """Every parameter's size :math:`s_j` (module docstring) for rows ``A`` and torques ``y``."""
    duration = float(np.sum(weights))
    torque_rms = np.sqrt(_torque_mean_square(y, weights))
    prior = model.true_parameters(model.robot)
    scales = np.empty(len(model.names))
    b = model.n_base
    scales[:b] = parameter_scales(model.robot, prior[:b], tuple(model.base.names))
    for k, (_, j) in enumerate(model.terms):
        column = A[:, j, b + k]
        rms = float(np.sqrt(weights @ column**2 / duration))
        floor = _TERM_FLOOR * torque_rms[j] / rms if rms > 0 else 1.0
        scales[b + k] = abs(float(theta[b + k])) + floor
    return scales


def excited_error(assessment: Assessment, theta: FloatArray, reference: FloatArray) -> FloatArray:
    """:math:`|u^T S^{-1}(\\hat\\theta_b - \\theta_b)|` along each excited base direction ``u``.

    The error of each excited combination of base parameters as a share of their sizes
    (1 = 100 %), weakest direction first.
    """
    excitation = assessment.excitation
    b = len(excitation.names)
    error = (np.asarray(theta)[:b] - np.asarray(reference)[:b]) / excitation.scales
    values, vectors = np.linalg.eigh(excitation.normalized)
    excited = values >= excitation.threshold
    return np.asarray(np.abs(vectors[:, excited].T @ error))
