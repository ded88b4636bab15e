r"""The Coulomb term's smoothing velocity, fitted per joint (``smoothing="auto"``).

Real friction is not a step: a joint's friction rises over a velocity range that depends on
its gear and lubrication (a sigmoid of width :math:`\sim 0.1` rad/s on the Panda's joints; C.
Gaz et al., IEEE RA-L 4(4), 2019). With the Coulomb term :math:`F_c \tanh(\dot q / v_s)`, the
smoothing velocity :math:`v_s` is that width. The model is linear in every parameter but
:math:`v_s`, so :math:`v_s` is found per joint by a search: for each joint in turn (two
sweeps), every candidate of :data:`CANDIDATES` replaces that joint's Coulomb column and the
weighted least-squares fit is solved again; the candidate of the smallest weighted residual is
kept. The weights are those of a first weighted fit with the default smoothing.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._validation import FloatArray
from .least_squares import weighted_least_squares
from .model import IdentificationModel
from .rows import Rows, coulomb_columns
from .signals import Segment

#: Trial smoothing velocities [rad/s, m/s]: 28 values, 25 % apart, from 2 mrad/s to 1 rad/s.
CANDIDATES = np.geomspace(0.002, 1.0, 28)
#: Sweeps over the joints.
SWEEPS = 2


def fit_smoothing(
    model: IdentificationModel,
    segments: Sequence[Segment],
    rows: Rows,
    formulation: str,
    cutoff: float,
    *,
    prior: FloatArray,
    sizes: FloatArray,
) -> FloatArray:
    """Per-joint :math:`v_s` (module docstring); ``rows.A``'s Coulomb columns are updated.

    Joints without a Coulomb term keep ``model.smoothing``.
    """
    smoothing = model.smoothing.copy()
    columns = {j: model.n_base + k for k, (kind, j) in enumerate(model.terms) if kind == "coulomb"}
    if not columns:
        return smoothing
    weights = 1.0 / weighted_least_squares(rows.A, rows.y, prior=prior, scales=sizes).noise
    fit = _NormalEquations(rows, weights, prior, sizes)
    trials = {j: coulomb_columns(segments, j, CANDIDATES, formulation, cutoff) for j in columns}
    for _ in range(SWEEPS):
        for joint, column in columns.items():
            costs = [fit.cost(joint, column, trial) for trial in trials[joint].T]
            best = int(np.argmin(costs))
            smoothing[joint] = float(CANDIDATES[best])
            fit.cost(joint, column, trials[joint][:, best])
            rows.A[:, joint, column] = trials[joint][:, best]
    return smoothing


class _NormalEquations:
    """The weighted, scaled least-squares fit, updated one column at a time.

    With :math:`B = W A S` and :math:`r_0 = W(y - A\theta_0)`, the residual of the best fit
    is :math:`r_0^T r_0 - g^T G^{+} g`, :math:`G = B^T B`, :math:`g = B^T r_0`; replacing one
    column of :math:`A` changes one row and column of :math:`G` and one entry of :math:`g`
    (the Coulomb terms' prior is zero, so :math:`r_0` does not change).
    """

    def __init__(self, rows: Rows, weights: FloatArray, prior: FloatArray, sizes: FloatArray):
        p = rows.A.shape[2]
        self.weights, self.sizes, self.n = weights, sizes, rows.A.shape[1]
        self.B = (rows.A * weights[None, :, None]).reshape(-1, p) * sizes[None, :]
        self.r0 = ((rows.y - np.einsum("kip,p->ki", rows.A, prior)) * weights[None, :]).ravel()
        self.G, self.g = self.B.T @ self.B, self.B.T @ self.r0
        self.base = float(self.r0 @ self.r0)

    def cost(self, joint: int, column: int, values: FloatArray) -> float:
        """The weighted residual with ``values`` as ``column`` (on ``joint``'s rows)."""
        new = np.zeros(self.B.shape[0])
        new[joint :: self.n] = values * self.weights[joint] * self.sizes[column]
        self.B[:, column] = new
        self.G[:, column] = self.G[column, :] = self.B.T @ new
        self.g[column] = float(new @ self.r0)
        try:  # a small symmetric solve (a least-squares one costs far more on a busy machine)
            delta = np.linalg.solve(self.G, self.g)
        except np.linalg.LinAlgError:  # a direction the data misses entirely
            delta = np.linalg.lstsq(self.G, self.g, rcond=1e-13)[0]
        return self.base - float(self.g @ delta)
