r"""Base parameters: the identifiable combinations of the standard parameters, by QR.

Many columns of the regressor :math:`Y` are zero or linear combinations of others at every
state, so only :math:`r` combinations :math:`\theta_b = K \pi` of the :math:`p` standard
parameters affect the torques. Stacking :math:`Y` at random states into :math:`W` and taking a
QR decomposition with column pivoting, :math:`W P = Q [R_1\ R_2]`, the first :math:`r` pivoted
columns are independent and the others are :math:`W_2 = W_1 R_1^{-1} R_2`, so

.. math:: Y \pi = Y_1 (\pi_1 + R_1^{-1} R_2\, \pi_2) = Y_b\, \theta_b,
   \qquad K = [I \;\; R_1^{-1} R_2]\, P^T .
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_vector
from ..exceptions import DimensionError, InvalidValueError, NotIdentifiableError
from .robot import Robot

#: Relative tolerance on ``|R_ii| / |R_00|`` below which a pivot counts as zero.
DEFAULT_TOLERANCE = 1e-8
#: Entries of R1⁻¹R2 below this (absolute) are round-off and set to zero.
_CLEAN = 1e-10


@dataclass(frozen=True)
class BaseParameters:
    """The base-parameter map of a robot.

    Attributes:
        rank: Number of base parameters :math:`r`.
        independent: Indices (ascending) of the standard parameters whose regressor columns
            form the base regressor: :math:`Y_b = Y[:, \\text{independent}]`.
        K: The :math:`r \\times p` map :math:`\\theta_b = K \\pi`.
        names: A readable name for each base parameter, the combination it stands for.
        standard_names: Names of the :math:`p` standard parameters.
        tolerance: Relative pivot tolerance used for the rank.
        pivots: :math:`|R_{ii}| / |R_{00}|` of the stacked regressor (diagnostics).
    """

    rank: int
    independent: tuple[int, ...]
    K: FloatArray
    names: tuple[str, ...]
    standard_names: tuple[str, ...]
    tolerance: float
    pivots: FloatArray

    @classmethod
    def from_robot(
        cls,
        robot: Robot,
        *,
        samples: int | None = None,
        seed: int = 0,
        tolerance: float = DEFAULT_TOLERANCE,
    ) -> BaseParameters:
        """Compute the base parameters of ``robot`` from regressors at random states.

        Args:
            robot: The robot.
            samples: Number of random states; default enough for about 10 rows per column.
            seed: Seed of the random states (the result is deterministic).
            tolerance: Relative tolerance on :math:`|R_{ii}|` for the rank.
        """
        if not 0.0 < tolerance < 1.0:
            raise InvalidValueError("tolerance", f"must be in (0, 1), got {tolerance}")
        p = 10 * robot.n_bodies
        if samples is None:
            samples = max(30, int(np.ceil(10 * p / robot.nv)))
        if samples < 1:
            raise InvalidValueError("samples", f"must be >= 1, got {samples}")
        rng = np.random.default_rng(seed)
        spans = np.array([_sample_span(j.kind) for j in robot.joints])
        rows = []
        for _ in range(samples):
            q = robot.configuration(rng.uniform(-spans, spans))
            qdot, v, a = (rng.standard_normal(robot.nv) for _ in range(3))
            rows.append(robot.regressor(q, qdot, v, a))
        return cls.from_regressor(np.vstack(rows), robot.parameter_names, tolerance=tolerance)

    @classmethod
    def from_regressor(
        cls,
        W: ArrayLike,
        standard_names: tuple[str, ...] | None = None,
        *,
        tolerance: float = DEFAULT_TOLERANCE,
    ) -> BaseParameters:
        """Compute the base parameters from a stacked regressor ``W`` (rows: samples x joints)."""
        import scipy.linalg  # imported on use: it is slow to import

        W = np.asarray(W, dtype=float)
        if W.ndim != 2:
            raise DimensionError("W", (-1, -1), W.shape)
        p = W.shape[1]
        names = standard_names or tuple(f"pi{i}" for i in range(p))
        # The rank comes from the pivoted QR (rank-revealing).
        R = scipy.linalg.qr(W, mode="r", pivoting=True)[0]
        diag = np.abs(np.diag(R))
        top = diag[0] if diag.size and diag[0] > 0 else 1.0
        pivots = np.zeros(p)
        pivots[: diag.size] = diag / top
        rank = int(np.sum(pivots > tolerance))
        # Which columns to keep: the earliest independent ones in Pinocchio's order (proximal
        # bodies first), so that distal parameters regroup into proximal ones as in the
        # classical rules (e.g. ``link1.Izz + m·l1²·link2.m``). An unpivoted QR tells which
        # column adds a new direction; if round-off makes it disagree with the rank, the
        # pivoted choice is used instead.
        R0 = scipy.linalg.qr(W, mode="r")[0]
        fresh = np.abs(np.diag(R0)) > tolerance * top
        chosen = np.flatnonzero(fresh)
        if chosen.size != rank:
            chosen = np.sort(scipy.linalg.qr(W, mode="r", pivoting=True)[1][:rank])
        independent_idx = chosen
        dependent_idx = np.setdiff1d(np.arange(p), chosen)
        order = np.concatenate([independent_idx, dependent_idx])
        R = scipy.linalg.qr(W[:, order], mode="r")[0]
        R1, R2 = R[:rank, :rank], R[:rank, rank:]
        beta = scipy.linalg.solve_triangular(R1, R2) if rank else np.zeros((0, p - rank))
        beta[np.abs(beta) < _CLEAN] = 0.0
        K = np.zeros((rank, p))
        K[np.arange(rank), independent_idx] = 1.0
        K[:, dependent_idx] = beta
        independent = tuple(int(i) for i in independent_idx)
        return cls(
            rank=rank,
            independent=independent,
            K=K,
            names=tuple(_combination(row, names, i) for row, i in zip(K, independent, strict=True)),
            standard_names=tuple(names),
            tolerance=tolerance,
            pivots=pivots,
        )

    @property
    def n_standard(self) -> int:
        """Number of standard parameters :math:`p`."""
        return int(self.K.shape[1])

    def from_standard(self, pi: ArrayLike) -> FloatArray:
        """Base parameters :math:`\\theta_b = K \\pi` of standard parameters ``pi``."""
        values = pi.values if hasattr(pi, "values") else pi
        return self.K @ as_vector("pi", values, self.n_standard)

    def reduce(self, Y: FloatArray) -> FloatArray:
        """Base regressor :math:`Y_b`: the independent columns, :math:`Y_b \\theta_b = Y \\pi`."""
        Y = np.asarray(Y)
        if Y.ndim != 2 or Y.shape[1] != self.n_standard:
            raise DimensionError("Y", (-1, self.n_standard), Y.shape)
        return Y[:, self.independent]

    def express(self, L: ArrayLike, *, tolerance: float = 1e-8) -> FloatArray:
        """The matrix :math:`T` with :math:`L \\pi = T \\theta_b` for every :math:`\\pi`.

        Every identifiable linear combination of the standard parameters (a row of ``L``) is
        a combination of the base parameters.

        Raises:
            NotIdentifiableError: A row of ``L`` is not identifiable.
        """
        L = np.atleast_2d(np.asarray(L, dtype=float))
        if L.shape[1] != self.n_standard:
            raise DimensionError("L", (-1, self.n_standard), L.shape)
        # Since K[:, independent] = I, T = L[:, independent] would hold when L is identifiable;
        # the least-squares solve is the same and also measures the residual.
        T = np.linalg.lstsq(self.K.T, L.T, rcond=None)[0].T
        scale = max(float(np.linalg.norm(L)), 1e-300)
        residual = float(np.linalg.norm(T @ self.K - L)) / scale
        if residual > tolerance:
            raise NotIdentifiableError(residual)
        return T


def _sample_span(kind: str) -> float:
    """Half-width of the random joint coordinates: ±π for angles, ±1 m for prismatic joints."""
    return 1.0 if kind == "prismatic" else np.pi


def _combination(row: FloatArray, names: tuple[str, ...] | list[str], lead: int) -> str:
    """Readable ``a + 2.46364·b - 0.5·c`` for one row of K, led by its term ``lead`` (= 1)."""
    terms = [names[lead]]
    for index in (int(i) for i in np.flatnonzero(row) if i != lead):
        coefficient = float(row[index])
        magnitude = abs(coefficient)
        text = names[index] if abs(magnitude - 1.0) < 1e-12 else f"{magnitude:.6g}·{names[index]}"
        terms.append(f"{'-' if coefficient < 0 else '+'} {text}")
    return " ".join(terms)


def short_name(name: str) -> str:
    """A base parameter's leading term (``link1.Izz + ...`` -> ``link1.Izz+``)."""
    head = name.split(" ")[0]
    return head + ("+" if " " in name else "")
