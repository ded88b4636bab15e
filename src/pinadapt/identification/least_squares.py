r"""Weighted least squares with per-joint weights: Gautier's classical estimator.

The filtered torques of every kept sample :math:`k` and joint :math:`i` give one equation
:math:`y_{ki} = A_{ki}\,\theta + \rho_{ki}`. Ordinary least squares first; then each
joint's residual variance

.. math:: \hat\sigma_i^2 = \frac{\|y_i - A_i\hat\theta\|^2}{m - p_i}

(:math:`m` samples, :math:`p_i` parameters that appear in joint :math:`i`'s equations)
weights its equations by :math:`1/\hat\sigma_i`, and the two steps repeat until the weights
settle. The covariance of the estimate is :math:`(A^T \Sigma^{-1} A)^{-1}`,
:math:`\Sigma = \mathrm{diag}(\hat\sigma_i^2)`, and each parameter's standard deviation is
the square root of its diagonal (M. Gautier, "Dynamic identification of robots with power
model", ICRA 1997; M. Gautier and W. Khalil, "Exciting trajectories for the identification
of base inertial parameters of robots", IJRR 11(4), 1992). The samples are kept at 1.8 times the
filter's cut-off (:mod:`~pinadapt.identification.signals`), where filtered white noise is
uncorrelated from sample to sample, so that these deviations are honest for sensor noise
(residuals of a model error are correlated, and their deviation is then understated).

The solve is done in scaled coordinates :math:`\theta = \theta_0 + S\delta`
(:math:`S = \mathrm{diag}(s)`, the parameters' sizes) with the minimum-norm :math:`\delta`:
a direction that the data does not determine at all stays at the prior :math:`\theta_0`
instead of wherever round-off puts it; every other direction is the plain least-squares
value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray

#: Most re-weighting iterations.
MAX_ITERATIONS = 20
#: The weights have settled when no joint's deviation changes by more than this (relative).
TOLERANCE = 1e-4
#: Singular values of the scaled, weighted regressor below this (relative) count as zero.
RCOND = 1e-12


@dataclass(frozen=True)
class LeastSquares:
    """A weighted least-squares fit.

    Attributes:
        theta: The estimate.
        covariance: Its covariance :math:`(A^T\\Sigma^{-1}A)^{-1}` (a pseudo-inverse; infinite
            variance for a parameter with a component along a direction the data misses).
        noise: :math:`\\hat\\sigma_i` per joint, the residuals' deviation [N·m, N].
        iterations: Re-weighting iterations done.
        condition_number: Of the weighted regressor with columns scaled by the sizes.
        rank: Numerical rank of that matrix.
    """

    theta: FloatArray
    covariance: FloatArray
    noise: FloatArray
    iterations: int
    condition_number: float
    rank: int

    @property
    def sigma(self) -> FloatArray:
        """Standard deviation of each parameter."""
        return np.asarray(np.sqrt(np.maximum(np.diag(self.covariance), 0.0)))


def weighted_least_squares(
    A: FloatArray, y: FloatArray, *, prior: FloatArray, scales: FloatArray
) -> LeastSquares:
    """Gautier's weighted least squares (module docstring).

    Args:
        A: Rows, ``samples x joints x parameters``.
        y: Filtered torques, ``samples x joints``.
        prior: :math:`\\theta_0`, where undetermined directions stay.
        scales: The parameters' sizes :math:`s`.
    """
    m, n, _ = A.shape
    per_joint = np.array([np.count_nonzero(np.linalg.norm(A[:, i, :], axis=0)) for i in range(n)])
    dof = np.maximum(m - per_joint, 1)
    sigma = np.ones(n)
    theta = prior
    iterations = 0
    for iterations in range(1, MAX_ITERATIONS + 1):
        theta, _ = _solve(A, y, 1.0 / sigma, prior, scales)
        residual = y - np.einsum("kip,p->ki", A, theta)
        updated = np.sqrt(np.sum(residual**2, axis=0) / dof)
        floor = max(float(np.max(updated)) * 1e-6, 1e-300)
        updated = np.maximum(updated, floor)
        settled = np.max(np.abs(updated / sigma - 1.0)) < TOLERANCE
        sigma = updated
        if settled and iterations > 1:
            break
    theta, (_, s, Vt) = _solve(A, y, 1.0 / sigma, prior, scales)
    keep = s > RCOND * s[0]
    inverse = (Vt[keep].T / s[keep] ** 2) @ Vt[keep]
    covariance = scales[:, None] * inverse * scales[None, :]
    undetermined = np.sum(Vt[~keep] ** 2, axis=0) > 1e-12  # in a direction the data misses
    covariance[undetermined, undetermined] = np.inf
    return LeastSquares(
        theta=theta,
        covariance=covariance,
        noise=sigma,
        iterations=iterations,
        condition_number=float(s[0] / s[keep][-1]) if np.all(keep) else float("inf"),
        rank=int(np.count_nonzero(keep)),
    )


def _solve(
    A: FloatArray, y: FloatArray, weights: FloatArray, prior: FloatArray, scales: FloatArray
) -> tuple[FloatArray, tuple[FloatArray, FloatArray, FloatArray]]:
    """:math:`\\theta_0 + S\\delta` with the minimum-norm weighted least-squares :math:`\\delta`."""
    p = A.shape[2]
    weighted = (A * weights[None, :, None]).reshape(-1, p) * scales[None, :]
    target = ((y - np.einsum("kip,p->ki", A, prior)) * weights[None, :]).ravel()
    U, s, Vt = np.linalg.svd(weighted, full_matrices=False)
    keep = s > RCOND * s[0]
    delta = Vt[keep].T @ ((U[:, keep].T @ target) / s[keep])
    return prior + scales * delta, (U, s, Vt)
