r"""The Slotine–Li regressor on Pinocchio.

For a rigid fixed-base arm with standard inertial parameters :math:`\pi` (10 per body),

.. math:: Y(q, \dot q, v, a)\,\pi = M(q)\,a + C(q, \dot q)\,v + g(q),

with :math:`C` the Christoffel-consistent Coriolis matrix (the one
``pinocchio.computeCoriolisMatrix`` returns, for which :math:`\dot M - 2C` is skew).

Pinocchio's ``computeJointTorqueRegressor(q, w, a)`` gives the regressor of
:math:`M a + C(q, w)\,w + g`: the velocity enters *twice*. Calling it with ``(q, v, a)`` gives
:math:`C(q, v)\,v`, not the :math:`C(q, \dot q)\,v` the adaptive law needs. The exact
construction used here needs two calls. For the Christoffel :math:`C`, :math:`C(q, w)\,u` is
bilinear and symmetric in :math:`(w, u)`, so with :math:`h(w) = C(q, w)\,w`,
:math:`x = (\dot q + v)/2` and :math:`y = (\dot q - v)/2`:

.. math:: h(x) - h(y) = C(q, x + y)(x - y) = C(q, \dot q)\,v .

Hence :math:`Y = Y_{\mathrm{rnea}}(q, x, a) - Y^{0}_{\mathrm{rnea}}(q, y, 0)`, the second
regressor taken on a copy of the model with zero gravity (so that :math:`g` is not subtracted).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray
from ..exceptions import DimensionError


class SlotineLiRegressor:
    """Evaluates :math:`Y(q, \\dot q, v, a)` for one Pinocchio model, reusing its ``Data``.

    Not thread-safe: each instance owns the Pinocchio ``Data`` it writes into.

    Args:
        model: A fixed-base Pinocchio model. It is not modified; a zero-gravity copy is kept.
    """

    def __init__(self, model: pin.Model) -> None:
        self._model = model
        self._data = model.createData()
        self._model_no_gravity = pin.Model(model)
        self._model_no_gravity.gravity = pin.Motion.Zero()
        self._data_no_gravity = self._model_no_gravity.createData()
        self._zero = np.zeros(model.nv)
        self.shape = (model.nv, 10 * (model.njoints - 1))

    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """Return the ``nv`` x ``10·nbodies`` regressor (a new array).

        Args:
            q: Configuration [rad, m] (size ``nq``).
            qdot: Joint velocity [rad/s, m/s] (size ``nv``).
            v: The velocity that multiplies :math:`C` (e.g. :math:`\\dot q_r`).
            a: The acceleration that multiplies :math:`M` (e.g. :math:`\\ddot q_r`).
        """
        try:
            if qdot.shape != v.shape:  # qdot + v would broadcast a wrong size silently
                self._raise_for_shapes(q, qdot, v, a)
            x = qdot + v
            x *= 0.5
            y = qdot - v
            y *= 0.5
            return self.split(q, x, y, a)
        except (ValueError, RuntimeError, TypeError, AttributeError):
            self._raise_for_shapes(q, qdot, v, a)
            raise

    def split(self, q: FloatArray, x: FloatArray, y: FloatArray, a: FloatArray) -> FloatArray:
        """The regressor from :math:`x = (\\dot q + v)/2` and :math:`y = (\\dot q - v)/2`.

        The controller has :math:`y = s/2` at hand (:math:`v = \\dot q_r`), which saves
        two vector operations on the hot path. No size checks.
        """
        Y = pin.computeJointTorqueRegressor(self._model, self._data, q, x, a)
        Y -= pin.computeJointTorqueRegressor(
            self._model_no_gravity, self._data_no_gravity, q, y, self._zero
        )
        if Y.ndim == 1:  # Pinocchio returns a 1 x p matrix as a vector
            Y = Y.reshape(1, -1)
        return Y

    def _raise_for_shapes(self, q: ArrayLike, qdot: ArrayLike, v: ArrayLike, a: ArrayLike) -> None:
        expected = {"q": self._model.nq, "qdot": self._model.nv, "v": self._model.nv}
        expected["a"] = self._model.nv
        for name, value in zip(expected, (q, qdot, v, a), strict=True):
            shape = np.shape(value)
            if shape != (expected[name],):
                raise DimensionError(name, (expected[name],), shape) from None
