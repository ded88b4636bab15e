r"""From an arm's logs to an identified model: :func:`identify`.

The steps: the logs are combined (:func:`~.log.combine`); each segment is resampled and
filtered without phase lag (:mod:`~.signals`); the filtered equations are formed at samples
kept at 1.8 times the cut-off (:mod:`~.rows`, the momentum formulation by default);
Gautier's weighted least squares fits them (:mod:`~.least_squares`); what the data excited
is assessed (:mod:`~.diagnostics`); and, with ``physical=True``, the physically consistent
estimate is the semidefinite program of :mod:`~.physical`, started from the same weights.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..control.friction import DEFAULT_SMOOTHING
from ..exceptions import InvalidValueError, MissingDependencyError
from ..model.pseudo_inertia import is_physically_consistent
from ..model.robot import Robot
from .diagnostics import assess, parameter_sizes
from .least_squares import weighted_least_squares
from .log import Log, combine, read_log
from .model import IdentificationModel
from .physical import DEFAULT_REGULARIZATION, cvxpy_module, is_physical, physical_fit
from .result import Identification
from .rows import Rows, build_rows, check_formulation
from .signals import check_cutoff, segments
from .smoothing import fit_smoothing


def identify(
    robot: Robot,
    logs: Log | str | Path | Sequence[Log | str | Path],
    *,
    friction: str = "none",
    offset: bool = False,
    armature: bool = False,
    physical: bool = False,
    cutoff: float | None = None,
    formulation: str = "momentum",
    smoothing: ArrayLike | str = "auto",
    regularization: float = DEFAULT_REGULARIZATION,
) -> Identification:
    """Identify ``robot``'s base parameters (and the chosen terms) from its logs.

    Args:
        robot: The arm (kinematics; its inertias are the prior).
        logs: One or more logs (:class:`~.log.Log`, or files read with :func:`read_log`).
        friction: ``"none"``, ``"viscous"``, ``"coulomb"`` or ``"both"`` (per joint).
        offset: Fit a torque offset per joint (torque-sensor bias).
        armature: Fit an armature (rotor inertia) per joint.
        physical: Return the physically consistent estimate (needs cvxpy:
            ``pip install 'pinadapt[identify]'``); the least-squares one is kept as
            ``unconstrained``.
        cutoff: Cut-off of the zero-phase low-pass filter [Hz]; default
            :data:`~.signals.DEFAULT_CUTOFF` (at most a fifth of the sampling rate).
        formulation: ``"momentum"`` (no acceleration; default) or ``"acceleration"``.
        smoothing: :math:`v_s` [rad/s, m/s] of the Coulomb term's :math:`\\tanh`: one value,
            one per joint, or ``"auto"`` (default): fitted per joint
            (:mod:`~.smoothing`).
        regularization: :math:`\\gamma` of the physically consistent estimate.

    Raises:
        LogError: A log cannot be used (see :func:`read_log`), or is too short for the filter.
        UnknownNameError: An unknown friction model or formulation.
        MissingDependencyError: ``physical=True`` without cvxpy.
    """
    check_formulation(formulation)
    if physical:
        cvxpy_module()  # fail before the work
    search = isinstance(smoothing, str)
    if search and smoothing != "auto":
        raise InvalidValueError(
            "smoothing", f"must be 'auto' or velocities [rad/s], got {smoothing!r}"
        )
    terms: dict[str, Any] = {"friction": friction, "offset": offset, "armature": armature}
    start = DEFAULT_SMOOTHING if search else smoothing
    model = IdentificationModel(robot, smoothing=start, **terms)
    items = [logs] if isinstance(logs, (Log, str, Path)) else list(logs)
    log = combine([item if isinstance(item, Log) else read_log(item, robot) for item in items])
    frequency = check_cutoff(cutoff, log)
    pieces = segments(log, frequency)
    rows = build_rows(model, pieces, formulation, frequency)
    prior = model.true_parameters(robot)
    sizes = parameter_sizes(model, rows.A, rows.y, rows.weights, prior)
    if search and any(kind == "coulomb" for kind, _ in model.terms):
        fitted = fit_smoothing(
            model, pieces, rows, formulation, frequency, prior=prior, sizes=sizes
        )
        model = IdentificationModel(robot, smoothing=fitted, base=model.base, **terms)
    fit = weighted_least_squares(rows.A, rows.y, prior=prior, scales=sizes)
    common: dict[str, Any] = {
        "model": model,
        "covariance": fit.covariance,
        "noise": fit.noise,
        "cutoff": frequency,
        "formulation": formulation,
        "condition_number": fit.condition_number,
        "data": {
            **log.summary(),
            "segments_used": len(pieces),
            "equations": int(rows.y.size),
            "cutoff_hz": frequency,
        },
    }
    unconstrained = Identification(
        theta=fit.theta,
        assessment=assess(model, rows.A, rows.y, rows.weights, fit.theta),
        physical=_checked(model, fit.theta),
        **common,
    )
    if not physical:
        return unconstrained
    return _physical(unconstrained, rows, regularization, common)


def _physical(
    unconstrained: Identification, rows: Rows, regularization: float, common: dict[str, Any]
) -> Identification:
    """The physically consistent estimate from the rows and weights of the least-squares one."""
    model = unconstrained.model
    solution = physical_fit(
        model, rows.A, rows.y, unconstrained.noise, regularization=regularization
    )
    bodies = solution.standard.reshape(-1, 10)
    return Identification(
        theta=solution.theta,
        assessment=assess(model, rows.A, rows.y, rows.weights, solution.theta),
        physical=bool(is_physically_consistent(bodies)) and _terms_ok(model, solution.theta),
        standard=solution.standard,
        unconstrained=unconstrained,
        solver=solution.solver,
        **common,
    )


def _checked(model: IdentificationModel, theta: np.ndarray) -> bool | None:
    try:
        return is_physical(model, theta)
    except MissingDependencyError:
        return None if _terms_ok(model, theta) else False


def _terms_ok(model: IdentificationModel, theta: np.ndarray) -> bool:
    b = model.n_base
    return all(theta[b + k] >= 0.0 for k, (kind, _) in enumerate(model.terms) if kind != "offset")
