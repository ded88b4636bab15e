r"""A physically consistent estimate: a semidefinite program regularised toward the URDF.

Least squares fits the base parameters, which need not belong to any arm of rigid bodies.
Here every body's standard parameters :math:`\pi_b` are unknowns, through its pseudo-inertia
:math:`J_b` (:mod:`pinadapt.model.pseudo_inertia`; :math:`J_b \succ 0` exactly when the
parameters are those of a body with a positive mass density), the base parameters are
:math:`\theta_b = K\pi`, friction and armature are non-negative, and

.. math::
   \min_{J_b,\ \phi}\ \bigl\|\Sigma^{-1/2}(A\,[K\pi(J);\ \phi] - y)\bigr\|^2
   + \gamma \sum_b \Bigl(-\log\det J_b + \operatorname{tr}(J_{0,b}^{-1} J_b)\Bigr)

(the weighted least-squares fit with the per-joint deviations :math:`\Sigma` of the
unconstrained estimate, plus :math:`\gamma` times the log-det (Bregman) divergence of each
:math:`J_b` from the URDF's :math:`J_{0,b}`, up to constants). The divergence is convex, keeps
every :math:`J_b` strictly positive definite, and decides the directions the data leaves open:
there the estimate stays as close to the URDF as the data allows (T. Lee, P. M. Wensing and
F. C. Park, "Geometric robot dynamic identification: a convex programming approach", IEEE
Transactions on Robotics 36(2), 2020). With :math:`\gamma` (``regularization``) small the
fit dominates every direction the data determines. The fit term is compressed by a QR
decomposition of the weighted rows, so the program has only :math:`10 n_b` + terms unknowns
whatever the log's length. Solved with cvxpy and Clarabel (SCS if Clarabel is missing):
``pip install 'pinadapt[identify]'``.

:func:`is_physical` answers whether a base-parameter vector is that of *some* physical arm:
the largest :math:`t \le 1` with :math:`J_b \succeq t\,J_{0,b}` for every body and
:math:`K\pi = \theta_b` is positive.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validation import FloatArray
from ..exceptions import MissingDependencyError, PinadaptError
from ..model.pseudo_inertia import pseudo_inertia
from .model import IdentificationModel

#: :math:`\gamma` of the log-det regularisation toward the URDF by default.
DEFAULT_REGULARIZATION = 1e-2
#: A prior pseudo-inertia's eigenvalues are raised to at least this share of the largest
#: body's, so that degenerate URDF bodies (point masses, massless links) have a prior.
_PRIOR_FLOOR = 1e-4
#: :math:`t^*` above which :func:`is_physical` says yes.
_FEASIBLE = 1e-9


@dataclass(frozen=True)
class PhysicalFit:
    """The physically consistent estimate.

    Attributes:
        theta: The parameters in the model's coordinates (base, then the terms).
        standard: Every body's 10 standard parameters :math:`\\pi`.
        solver: The solver that found it.
        status: Its status.
    """

    theta: FloatArray
    standard: FloatArray
    solver: str
    status: str


def cvxpy_module() -> Any:
    """cvxpy, or a :class:`~pinadapt.MissingDependencyError` naming the extra."""
    try:
        import cvxpy
    except ImportError:
        raise MissingDependencyError(
            "cvxpy", "identify", "the physically consistent estimate (physical=True)"
        ) from None
    return cvxpy


def physical_fit(
    model: IdentificationModel,
    A: FloatArray,
    y: FloatArray,
    noise: FloatArray,
    *,
    regularization: float = DEFAULT_REGULARIZATION,
) -> PhysicalFit:
    """Solve the program of the module docstring.

    Args:
        model: The identification model (its robot's inertias are the prior).
        A: The fitted rows, ``samples x joints x p``.
        y: The filtered torques.
        noise: Per-joint deviations of the unconstrained fit (the weights).
        regularization: :math:`\\gamma`.

    Raises:
        MissingDependencyError: cvxpy is not installed.
        PinadaptError: The solver failed.
    """
    cp = cvxpy_module()
    priors = prior_pseudo_inertias(model)
    Z, _, pi = _bodies(cp, model, priors)
    b, p = model.n_base, len(model.names)
    phi = cp.Variable(p - b) if p > b else None
    theta = model.base.K @ pi if phi is None else cp.hstack([model.base.K @ pi, phi])
    weighted = (A / noise[None, :, None]).reshape(-1, p)
    target = (y / noise[None, :]).ravel()
    Q, R = np.linalg.qr(weighted)
    objective = cp.sum_squares(R @ theta - Q.T @ target)
    # With J_b = L Z_b L^T (J_0 = L L^T): -log det J_b + tr(J_0^-1 J_b) = -log det Z_b + tr Z_b
    # up to a constant, and Z_b = I at the prior: the unknowns are well scaled.
    divergence = sum(-cp.log_det(Z_b) + cp.trace(Z_b) for Z_b in Z)
    constraints = []
    nonnegative = [k for k, (kind, _) in enumerate(model.terms) if kind != "offset"]
    if phi is not None and nonnegative:
        constraints.append(phi[nonnegative] >= 0)
    problem = cp.Problem(cp.Minimize(objective + regularization * divergence), constraints)
    solver = _solve(cp, problem)
    values = np.array(
        [
            L @ np.asarray(Z_b.value, dtype=float) @ L.T
            for Z_b, L in zip(Z, _factors(priors), strict=True)
        ]
    )
    standard = _standard(values)
    terms = np.zeros(0) if phi is None else np.asarray(phi.value, dtype=float)
    if nonnegative:
        terms[nonnegative] = np.maximum(terms[nonnegative], 0.0)  # solver round-off
    estimate = np.concatenate([model.base.from_standard(standard), terms])
    return PhysicalFit(estimate, standard, solver, str(problem.status))


def is_physical(model: IdentificationModel, theta: FloatArray) -> bool:
    """Whether ``theta`` is the parameters of some physical arm (module docstring).

    Friction and armature must be non-negative too; an absorbed armature is not checked.

    Raises:
        MissingDependencyError: cvxpy is not installed.
    """
    b = model.n_base
    for k, (kind, _) in enumerate(model.terms):
        if kind != "offset" and theta[b + k] < 0.0:
            return False
    cp = cvxpy_module()
    Z, _, pi = _bodies(cp, model, prior_pseudo_inertias(model))
    t = cp.Variable()
    constraints = [model.base.K @ pi == theta[:b], t <= 1.0]
    constraints += [Z_b - t * np.eye(4) >> 0 for Z_b in Z]
    problem = cp.Problem(cp.Maximize(t), constraints)
    try:
        _solve(cp, problem)
    except PinadaptError:
        return False
    return bool(t.value is not None and float(t.value) > _FEASIBLE)


def prior_pseudo_inertias(model: IdentificationModel) -> list[FloatArray]:
    """The URDF's pseudo-inertias, raised where degenerate (see :data:`_PRIOR_FLOOR`)."""
    J0 = pseudo_inertia(model.robot.standard_parameters().values.reshape(-1, 10))
    largest = max(float(np.max(np.linalg.eigvalsh(J0))), 1e-9)
    out = []
    for J in J0:
        values, vectors = np.linalg.eigh(J)
        raised = np.maximum(values, _PRIOR_FLOOR * largest)
        out.append((vectors * raised) @ vectors.T)
    return out


def _bodies(cp: Any, model: IdentificationModel, priors: list[FloatArray]) -> tuple[Any, Any, Any]:
    r"""Per body :math:`Z_b` (symmetric 4 x 4), :math:`J_b = L_b Z_b L_b^T`, and :math:`\pi(J)`."""
    Z = [cp.Variable((4, 4), symmetric=True) for _ in range(model.robot.n_bodies)]
    J = [L @ Z_b @ L.T for Z_b, L in zip(Z, _factors(priors), strict=True)]
    parts = []
    for J_b in J:
        parts += [
            J_b[3, 3],
            J_b[0, 3],
            J_b[1, 3],
            J_b[2, 3],
            J_b[1, 1] + J_b[2, 2],
            -J_b[0, 1],
            J_b[0, 0] + J_b[2, 2],
            -J_b[0, 2],
            -J_b[1, 2],
            J_b[0, 0] + J_b[1, 1],
        ]
    return Z, J, cp.hstack(parts)


def _factors(priors: list[FloatArray]) -> list[FloatArray]:
    """The Cholesky factors :math:`L_b` of the priors."""
    return [np.asarray(np.linalg.cholesky(J0), dtype=float) for J0 in priors]


def _standard(J: FloatArray) -> FloatArray:
    """Standard parameters of pseudo-inertias (the map of :func:`_bodies`)."""
    out = np.empty((J.shape[0], 10))
    out[:, 0] = J[:, 3, 3]
    out[:, 1:4] = J[:, :3, 3]
    out[:, 4] = J[:, 1, 1] + J[:, 2, 2]
    out[:, 5] = -J[:, 0, 1]
    out[:, 6] = J[:, 0, 0] + J[:, 2, 2]
    out[:, 7] = -J[:, 0, 2]
    out[:, 8] = -J[:, 1, 2]
    out[:, 9] = J[:, 0, 0] + J[:, 1, 1]
    return out.ravel()


def _solve(cp: Any, problem: Any) -> str:
    """Solve with Clarabel, else SCS; the solver's name."""
    installed = cp.installed_solvers()
    names = [s for s in ("CLARABEL", "SCS") if s in installed]
    if not names:
        raise MissingDependencyError("clarabel", "identify", "the semidefinite program")
    last = ""
    for name in names:
        try:
            problem.solve(solver=name)
        except cp.error.SolverError as error:
            last = str(error)
            continue
        if problem.status in ("optimal", "optimal_inaccurate"):
            return str(name)
        last = str(problem.status)
    raise PinadaptError(f"the semidefinite program was not solved ({last})")
