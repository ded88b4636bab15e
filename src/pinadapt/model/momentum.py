r"""The regressors of the momentum form of the dynamics, exactly, from one kinematics pass.

With the momentum :math:`p = M(q)\dot q` and the kinetic energy
:math:`T = \tfrac12 \dot q^T M(q) \dot q`, the dynamics of a rigid fixed-base arm read

.. math:: \tau = \dot p - C^T(q, \dot q)\,\dot q + g(q), \qquad
   C^T(q, \dot q)\,\dot q = \frac{\partial T}{\partial q}

(for the Christoffel-consistent :math:`C`, :math:`\dot M = C + C^T`, so
:math:`\dot M \dot q - C \dot q = C^T \dot q`, and Lagrange's equations give
:math:`\partial T / \partial q = \dot M \dot q - C \dot q`). Each term is linear in the
standard parameters :math:`\pi`. Body :math:`i` (local spatial velocity :math:`v_i`, spatial
inertia :math:`I_i`, constant in its frame) has :math:`T_i = \tfrac12 v_i^T I_i v_i`, so

.. math:: p_k = \sum_i \Bigl(\frac{\partial v_i}{\partial \dot q_k}\Bigr)^T I_i v_i, \quad
   \frac{\partial T}{\partial q_k} = \sum_i \Bigl(\frac{\partial v_i}{\partial q_k}\Bigr)^T
   I_i v_i, \quad g_k = \sum_i \Bigl(\frac{\partial v_i}{\partial \dot q_k}\Bigr)^T I_i a_i,

The local-frame kinematic derivatives :math:`\partial v_i/\partial q` and
:math:`\partial v_i/\partial \dot q` (the body Jacobian) come from
``pinocchio.computeForwardKinematicsDerivatives`` and ``getJointVelocityDerivatives``
(J. Carpentier and N. Mansard, "Analytical derivatives of rigid body dynamics algorithms",
RSS 2018). Each :math:`w^T I_i v_i` is :math:`w^T \Phi(v_i)\,\pi_i` with :math:`\Phi(v)` the
6 x 10 regressor of :math:`I v` (:func:`_inertia_regressor`), so :math:`Y_p` and :math:`Y_T`
are one batched product over the bodies; :math:`g`'s regressor is Pinocchio's torque regressor
at rest. No difference quotient.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .._validation import FloatArray


class MomentumTerms(NamedTuple):
    """The three regressors of the momentum form (each ``nv`` x ``10·nbodies``).

    Attributes:
        momentum: :math:`Y_p` with :math:`Y_p \\pi = M(q) \\dot q`.
        coriolis_transpose: :math:`Y_T` with :math:`Y_T \\pi = C^T(q, \\dot q) \\dot q =
            \\partial T / \\partial q`.
        gravity: :math:`Y_g` with :math:`Y_g \\pi = g(q)`.
    """

    momentum: FloatArray
    coriolis_transpose: FloatArray
    gravity: FloatArray


class MomentumRegressor:
    """Evaluates :class:`MomentumTerms` for one fixed-base Pinocchio model, reusing its ``Data``.

    Not thread-safe: each instance owns the Pinocchio ``Data`` it writes into. Joints must have
    one degree of freedom each (revolute, continuous, prismatic), as every arm pinadapt loads.

    Args:
        model: The model (not modified). Its inertias are not used; armature has no column.
    """

    def __init__(self, model: pin.Model) -> None:
        self._model = model
        self._data = model.createData()
        nb = model.njoints - 1
        self._nb, self._nv = nb, model.nv
        self._zero = np.zeros(model.nv)
        self._rows = np.array([model.joints[j].idx_v for j in range(1, nb + 1)], dtype=np.intp)

    def __call__(self, q: FloatArray, qdot: FloatArray) -> MomentumTerms:
        """:math:`(Y_p, Y_T, Y_g)` at :math:`(q, \\dot q)` (new arrays; no size checks)."""
        model, data, nb = self._model, self._data, self._nb
        pin.computeForwardKinematicsDerivatives(model, data, q, qdot, self._zero)
        # (nb, 2, 6, nv): ∂v_i/∂q and ∂v_i/∂q̇ (the body Jacobian) of each body, local frame.
        partials = np.array(
            [pin.getJointVelocityDerivatives(model, data, j, pin.LOCAL) for j in range(1, nb + 1)]
        )
        velocity = partials[:, 1] @ qdot  # v_i = J_i q̇, (nb, 6)
        # Y[k, body i] = (∂v_i/∂x_k)ᵀ Φ(v_i): rows ∂/∂q then ∂/∂q̇, (nb, 2 nv, 10).
        blocks = np.swapaxes(partials, 2, 3).reshape(nb, 2 * self._nv, 6) @ _inertia_regressor(
            velocity
        )
        Y_g = pin.computeJointTorqueRegressor(model, data, q, self._zero, self._zero)
        Y_T = self._arrange(blocks[:, : self._nv])
        Y_p = self._arrange(blocks[:, self._nv :])
        return MomentumTerms(Y_p, Y_T, np.asarray(Y_g).reshape(self._nv, 10 * nb))

    def _arrange(self, blocks: FloatArray) -> FloatArray:
        """(body i, row k, 10) blocks as the ``nv`` x ``10·nb`` regressor."""
        return np.ascontiguousarray(blocks.transpose(1, 0, 2).reshape(self._nv, 10 * self._nb))


#: Φ(v)'s nonzero entries: (row, column, component of v, sign), with
#: I v = (m v_l + v_a × mc, I_O v_a − v_l × mc) and π = (m, mc, Ixx, Ixy, Iyy, Ixz, Iyz, Izz).
_ENTRIES = (
    [(r, 0, r, 1.0) for r in range(3)]  # m v_l
    + [(0, 3, 4, 1.0), (0, 2, 5, -1.0), (1, 1, 5, 1.0)]  # v_a × mc
    + [(1, 3, 3, -1.0), (2, 2, 3, 1.0), (2, 1, 4, -1.0)]
    + [(3, 2, 2, 1.0), (3, 3, 1, -1.0), (4, 3, 0, 1.0)]  # -v_l × mc
    + [(4, 1, 2, -1.0), (5, 1, 1, 1.0), (5, 2, 0, -1.0)]
    + [(3, 4, 3, 1.0), (3, 5, 4, 1.0), (3, 7, 5, 1.0)]  # I_O v_a
    + [(4, 5, 3, 1.0), (4, 6, 4, 1.0), (4, 8, 5, 1.0)]
    + [(5, 7, 3, 1.0), (5, 8, 4, 1.0), (5, 9, 5, 1.0)]
)


def _linear_map() -> FloatArray:
    """:data:`_ENTRIES` as the 6 x 60 matrix :math:`B` with :math:`\\Phi(v)` = ``(v @ B)``."""
    out = np.zeros((6, 60))
    for row, column, source, sign in _ENTRIES:
        out[source, 10 * row + column] = sign
    return out


_PHI = _linear_map()


def _inertia_regressor(velocity: FloatArray) -> FloatArray:
    """:math:`\\Phi(v)` (6 x 10 per row of ``velocity``) with :math:`I v = \\Phi(v) \\pi`.

    Pinocchio's spatial inertia about the frame's origin, linear part first:
    :math:`I v = (m v_l - mc \\times v_a,\\ I_O v_a + mc \\times v_l)`.
    """
    return np.asarray(velocity @ _PHI).reshape(velocity.shape[0], 6, 10)


class MomentumRegressors(NamedTuple):
    """The momentum form's regressors in a parameterisation's coordinates (``nv`` x p each).

    Attributes:
        momentum: :math:`Y_p` with :math:`Y_p \\theta + b_p = M(q) \\dot q`.
        rest: :math:`Y_r` with :math:`Y_r \\theta + b_r = g(q) - C^T(q, \\dot q) \\dot q`
            plus the terms of the velocity alone the parameterisation models (friction at
            :math:`\\dot q`).
        momentum_known: :math:`b_p`, the known part of an affine parameterisation (``None``:
            zero).
        rest_known: :math:`b_r` (``None``: zero).
    """

    momentum: FloatArray
    rest: FloatArray
    momentum_known: FloatArray | None = None
    rest_known: FloatArray | None = None


def standard_momentum_regressors(
    regressor: MomentumRegressor, q: FloatArray, qdot: FloatArray
) -> MomentumRegressors:
    """:class:`MomentumRegressors` of the standard parameters: :math:`(Y_p, Y_g - Y_T)`."""
    terms = regressor(q, qdot)
    return MomentumRegressors(terms.momentum, terms.gravity - terms.coriolis_transpose)
