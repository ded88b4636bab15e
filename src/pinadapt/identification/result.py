"""What an identification gives: the estimate with its uncertainty, and its validation on a log."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from .._validation import FloatArray
from ..exceptions import LogError
from ..excitation.diagnostics import Excitation
from .diagnostics import Assessment, excited_error
from .log import Log
from .model import IdentificationModel
from .rows import filtered_prediction, torque_on_grid
from .signals import Segment, at_samples, segments


@dataclass(frozen=True)
class Validation:
    """How well an identified model predicts the torques of a log.

    Both the measured and the predicted torques go through the identification's zero-phase
    filter (the prediction as the fit formed it: for the momentum formulation
    :math:`\\tfrac{d}{dt}F[Y_p\\theta] + F[Y_r\\theta]`, no acceleration), over each segment
    without its filter edges.

    Attributes:
        joint_names: The joints.
        rms: RMS of the filtered torque error per joint [N·m, N].
        relative: ``rms`` / the RMS of the filtered measured torque.
        measured_rms: RMS of the filtered measured torque per joint.
        unfiltered_rms: RMS of the raw measured torque minus :meth:`Identification.predict`,
            at the log's own samples (includes all the sensor noise).
        samples: Samples compared.
        source: The log.
    """

    joint_names: tuple[str, ...]
    rms: FloatArray
    relative: FloatArray
    measured_rms: FloatArray
    unfiltered_rms: FloatArray
    samples: int
    source: str

    def report(self) -> str:
        """One line per joint: the RMS error [N·m] and its share of the measured RMS."""
        width = max(len(n) for n in self.joint_names)
        lines = [
            f"  {'joint':{width}s}  {'RMS error':>10s}  {'relative':>8s}  {'measured RMS':>12s}"
        ]
        for name, rms, rel, meas in zip(
            self.joint_names, self.rms, self.relative, self.measured_rms, strict=True
        ):
            lines.append(f"  {name:{width}s}  {rms:10.4g}  {100 * rel:7.2f}%  {meas:12.4g}")
        return "\n".join(lines)

    def as_dict(self) -> dict[str, Any]:
        """The validation as plain values (for TOML and JSON)."""
        return {
            "source": self.source,
            "samples": self.samples,
            "rms": dict(zip(self.joint_names, self.rms.tolist(), strict=True)),
            "relative": dict(zip(self.joint_names, self.relative.tolist(), strict=True)),
            "measured_rms": dict(zip(self.joint_names, self.measured_rms.tolist(), strict=True)),
            "unfiltered_rms": dict(
                zip(self.joint_names, self.unfiltered_rms.tolist(), strict=True)
            ),
        }


@dataclass(frozen=True)
class Identification:
    """An identified model of an arm, from its logs.

    Attributes:
        model: The identification model (robot, terms, names).
        theta: The estimate, in ``model.names`` order: base parameters, then the terms.
        covariance: Covariance of the (unconstrained) weighted least-squares estimate.
        noise: Per-joint deviation of the fit's residuals [N·m, N].
        assessment: What the data excited (:mod:`~pinadapt.identification.diagnostics`).
        cutoff: The zero-phase filter's cut-off [Hz].
        formulation: ``"momentum"`` or ``"acceleration"``.
        physical: Whether the estimate is that of a physical arm (every body's pseudo-inertia
            positive definite, friction and armature >= 0); ``None`` when it could not be
            checked (cvxpy missing).
        standard: The standard parameters of the physically consistent estimate, or ``None``.
        unconstrained: For a physically consistent estimate, the least-squares one.
        condition_number: Of the weighted, scaled regressor.
        data: A summary of the fitted logs.
        solver: The semidefinite solver used, if any.
    """

    model: IdentificationModel = field(repr=False)
    theta: FloatArray
    covariance: FloatArray = field(repr=False)
    noise: FloatArray
    assessment: Assessment = field(repr=False)
    cutoff: float
    formulation: str
    physical: bool | None
    standard: FloatArray | None = field(default=None, repr=False)
    unconstrained: Identification | None = field(default=None, repr=False)
    condition_number: float = float("nan")
    data: Mapping[str, Any] = field(default_factory=dict, repr=False)
    solver: str | None = None

    # ------------------------------------------------------------------ names
    @property
    def names(self) -> tuple[str, ...]:
        """The parameters' names."""
        return tuple(self.model.names)

    @property
    def parameters(self) -> Mapping[str, float]:
        """The estimate by name."""
        return MappingProxyType(dict(zip(self.names, self.theta.tolist(), strict=True)))

    @property
    def sigma(self) -> Mapping[str, float]:
        """Each parameter's standard deviation, by name (of the least-squares estimate)."""
        values = np.sqrt(np.maximum(np.diag(self.covariance), 0.0))
        return MappingProxyType(dict(zip(self.names, values.tolist(), strict=True)))

    @property
    def relative_sigma(self) -> Mapping[str, float]:
        """:math:`100\\,\\sigma_j / |\\hat\\theta_j|` [%] by name (``inf`` for a zero estimate)."""
        sigma = np.sqrt(np.maximum(np.diag(self.covariance), 0.0))
        with np.errstate(divide="ignore"):
            values = np.where(self.theta != 0.0, 100.0 * sigma / np.abs(self.theta), np.inf)
        return MappingProxyType(dict(zip(self.names, values.tolist(), strict=True)))

    @property
    def poorly_identified(self) -> tuple[str, ...]:
        """Parameters the data leaves open: unexcited, or a deviation over 10 % of the size."""
        sigma = np.sqrt(np.maximum(np.diag(self.covariance), 0.0))
        return self.assessment.poorly_identified(sigma)

    @property
    def excitation(self) -> Excitation:
        """The base parameters' excitation by the fitted data."""
        return self.assessment.excitation

    @property
    def base(self) -> FloatArray:
        """The base parameters, in ``BaseParameters.from_robot(robot)``'s coordinates."""
        return np.asarray(self.theta[: self.model.n_base])

    def term(self, kind: str) -> FloatArray:
        """Per joint, the ``kind`` term (``viscous``, ``coulomb``, ``offset``, ``armature``).

        Zero where the model has no such term or it is absorbed.
        """
        out = np.zeros(self.model.nv)
        for k, (name, j) in enumerate(self.model.terms):
            if name == kind:
                out[j] = self.theta[self.model.n_base + k]
        return out

    def excited_error(self, reference: Any) -> float:
        """Largest error along an excited base direction, as a share of the sizes (0.02: 2 %).

        ``reference`` is a parameter vector in ``names`` order (or just its base part).
        """
        errors = excited_error(self.assessment, self.theta, np.asarray(reference, dtype=float))
        return float(np.max(errors)) if errors.size else 0.0

    # ------------------------------------------------------------------ use
    def predict(self, log: Log) -> FloatArray:
        """The model's torques at the log's samples [N·m, N] (``samples x nv``).

        From the log's positions and velocities filtered as in the fit, with the
        acceleration the derivative of the filtered velocity; samples of segments too short
        for the filter are NaN.
        """
        _check_joints(self, log)
        return self._predict(log, segments(log, self.cutoff))

    def comparison(self, log: Log) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Times, filtered measured and filtered predicted torques of every segment's inside.

        What :meth:`validate` compares, for plots: ``(t, measured, predicted)``, the segments
        one after the other (``t`` in the log's time).
        """
        _check_joints(self, log)
        return self._compare(segments(log, self.cutoff))

    def validate(self, log: Log) -> Validation:
        """The filtered torque error on ``log`` per joint (see :class:`Validation`)."""
        _check_joints(self, log)
        pieces = segments(log, self.cutoff)
        _, measured, predicted = self._compare(pieces)
        rms = np.sqrt(np.mean((measured - predicted) ** 2, axis=0))
        measured_rms = np.sqrt(np.mean(measured**2, axis=0))
        with np.errstate(divide="ignore", invalid="ignore"):
            relative = np.where(measured_rms > 0, rms / measured_rms, np.inf)
        raw = log.tau - self._predict(log, pieces)
        inside = np.zeros(log.samples, dtype=bool)
        for segment in pieces:
            low, high = segment.t[segment.inner.start], segment.t[segment.inner.stop - 1]
            inside |= (log.t >= low) & (log.t <= high)
        return Validation(
            joint_names=tuple(self.model.joint_names),
            rms=rms,
            relative=relative,
            measured_rms=measured_rms,
            unfiltered_rms=np.sqrt(np.mean(raw[inside] ** 2, axis=0)),
            samples=int(measured.shape[0]),
            source=log.source,
        )

    def _predict(self, log: Log, pieces: list[Segment]) -> FloatArray:
        out = np.full((log.samples, self.model.nv), np.nan)
        for segment in pieces:
            grid = torque_on_grid(self.model, self.theta, segment)
            start, stop = segment.rows
            out[start:stop] = at_samples(segment, grid, log)
        return out

    def _compare(self, pieces: list[Segment]) -> tuple[FloatArray, FloatArray, FloatArray]:
        parts = []
        for segment in pieces:
            inner = segment.inner
            predicted = filtered_prediction(
                self.model, self.theta, segment, self.formulation, self.cutoff
            )
            parts.append((segment.t[inner], segment.tau[inner], predicted[inner]))
        t, measured, predicted = (np.concatenate([p[i] for p in parts]) for i in range(3))
        return t, measured, predicted


def _check_joints(identification: Identification, log: Log) -> None:
    if tuple(log.joint_names) != tuple(identification.model.joint_names):
        raise LogError(
            log.source,
            f"its joints ({', '.join(log.joint_names)}) are not those of the identified "
            f"model ({', '.join(identification.model.joint_names)})",
        )
