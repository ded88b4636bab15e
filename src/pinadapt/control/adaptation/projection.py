r"""Projection of an update onto the box's tangent cone in a gain's metric.

An estimate :math:`\hat\theta` at some bounds of the box may only move along the tangent cone
:math:`\mathcal T = \{\Delta : \Delta_i \ge 0 \text{ at a lower bound}, \Delta_i \le 0
\text{ at an upper bound}\}`. A law with the gain :math:`P` (and :math:`V_\theta =
\tfrac12 \tilde\theta^T P^{-1} \tilde\theta`) projects its update :math:`\Delta` in the metric
:math:`R = P^{-1}`,

.. math:: \Delta' = \arg\min_{\Delta' \in \mathcal T}
   \tfrac12 (\Delta' - \Delta)^T R\, (\Delta' - \Delta),

the polyhedral form of the projection operator of P. A. Ioannou and J. Sun, *Robust Adaptive
Control*, 1996, §4.4, and of M. Krstić, I. Kanellakopoulos and P. Kokotović, *Nonlinear and
Adaptive Control Design*, 1995, Appendix E (for one active constraint with normal
:math:`\nabla g`, :math:`\Delta' = \Delta - P\nabla g\,\nabla g^T\Delta / \nabla g^T P
\nabla g`). Its optimality conditions give :math:`\Delta' = \Delta + P_{:,S}\,D\mu` with
:math:`S` the components at a bound, :math:`D = \mathrm{diag}(\pm 1)` (+1 at a lower bound) and
multipliers :math:`\mu \ge 0`, so that for a truth :math:`\theta` inside the box

.. math:: \tilde\theta^T R\, \Delta' - \tilde\theta^T R\, \Delta
   = \textstyle\sum_{i \in S} \mu_i D_{ii} (\hat\theta_i - \theta_i) \le 0 :

the projection never raises :math:`\dot V`, and a component at its bound leaves it whenever
the projected update points inward. :math:`\mu` solves the dual, the bound-constrained quadratic
program :math:`\min_{\mu \ge 0} \tfrac12 \mu^T (D P_{SS} D) \mu + \mu^T D \Delta_S`, here by the
active-set method of C. L. Lawson and R. J. Hanson, *Solving Least Squares Problems*, 1974,
ch. 23 (exact after at most a few passes over the handful of components at a bound). A
component at both its bounds (``lower == upper``) is held: its multiplier is free.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..._validation import FloatArray


def tangent_cone_projection(
    update: FloatArray, gain: FloatArray, at_lower: Any, at_upper: Any
) -> FloatArray:
    """The update projected onto the box's tangent cone in the metric :math:`\\text{gain}^{-1}`.

    Args:
        update: :math:`\\Delta`, the law's update (size p).
        gain: :math:`P`, symmetric positive definite (p x p).
        at_lower: Which components sit at their lower bound (bool, size p).
        at_upper: Which components sit at their upper bound (bool, size p).

    Returns:
        :math:`\\Delta'` (a new array): components held at a bound are exactly 0, the others at
        a bound point into the box.
    """
    touching = np.flatnonzero(np.logical_or(at_lower, at_upper))
    sign = np.where(np.asarray(at_lower)[touching], 1.0, -1.0)
    held = np.logical_and(at_lower, at_upper)[touching]
    columns = gain[:, touching] * sign  # P_{:,S} D
    hessian = columns[touching] * sign[:, None]  # D P_SS D
    mu = _bounded_quadratic(hessian, sign * update[touching], held)
    out = update + columns @ mu
    inside = sign * out[touching]
    stopped = (mu != 0.0) | (inside < 0.0)  # on the bound: exactly 0 (round-off)
    out[touching[stopped]] = 0.0
    return np.asarray(out, dtype=float)


def _bounded_quadratic(
    hessian: FloatArray, linear: FloatArray, free: NDArray[np.bool_]
) -> FloatArray:
    """:math:`\\arg\\min \\tfrac12 \\mu^T H \\mu + c^T \\mu` s.t. :math:`\\mu_i \\ge 0` unless free.

    Lawson and Hanson's active set (their NNLS, ch. 23, on :math:`H = L L^T`): a passive set
    :math:`F` solved as equalities, grown by the most violated multiplier and shrunk by the
    longest feasible step when a multiplier would turn negative. :math:`H` is positive
    definite, so each solve is exact and the method ends after finitely many passes.
    """
    m = linear.size
    if m == 1:  # one component at a bound: the closed form
        mu = -linear / hessian[0]
        return mu if free[0] else np.maximum(mu, 0.0)
    mu = np.zeros(m)
    passive = free.copy()
    if passive.any():
        mu[passive] = np.linalg.solve(hessian[np.ix_(passive, passive)], -linear[passive])
    tolerance = 1e-13 * (float(np.abs(linear).max(initial=0.0)) + 1e-300)
    for _ in range(3 * m + 3):
        gradient = hessian @ mu + linear
        candidates = np.flatnonzero(~passive & (gradient < -tolerance))
        if candidates.size == 0:
            break
        entering = candidates[np.argmin(gradient[candidates])]
        passive[entering] = True
        for inner in range(m + 1):
            trial = np.zeros(m)
            trial[passive] = np.linalg.solve(hessian[np.ix_(passive, passive)], -linear[passive])
            if inner == 0 and trial[entering] <= 0.0:  # optimal up to round-off
                return mu
            negative = passive & ~free & (trial <= 0.0)
            if not negative.any():
                mu = trial
                break
            blocked = np.flatnonzero(negative)
            ratio = mu[blocked] / (mu[blocked] - trial[blocked])
            mu = mu + float(ratio.min()) * (trial - mu)
            mu[blocked[np.argmin(ratio)]] = 0.0  # the blocking one exactly (not round-off)
            passive &= free | (mu > 0.0)
            mu[~passive] = 0.0
    return mu
