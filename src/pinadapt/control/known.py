r"""Known torques: the parts of an identified model a controller does not adapt.

An identified model (``pinadapt identify``) has, besides its base parameters, per-joint
friction, armature and a torque offset. A controller that starts from it adapts the base
parameters and, where asked (``--adapt-friction``, ``--adapt-armature``), those terms; the
ones it does not adapt enter its torque as known, exactly as the model's own armature does
(an affine parameterisation :math:`Y\theta + b`):

.. math:: b(q, \dot q, v, a) = F_v\,v + F_c \tanh(v / v_s) + \mathrm{diag}(a_m)\,a + \tau_0,

evaluated, as the rest of the Slotine–Li regressor, at the reference velocity and
acceleration :math:`v = \dot q_r`, :math:`a = \ddot q_r`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray
from ..exceptions import DimensionError
from .parameterization import Parameterization, check_parameterization


class KnownTorque:
    """A parameterisation with known friction, armature and offset torques added.

    Args:
        rigid: The parameterisation the estimate lives in.
        viscous: :math:`F_v` per joint [N·m·s/rad] (default none).
        coulomb: :math:`F_c` per joint [N·m] (default none).
        smoothing: :math:`v_s` per joint [rad/s] of the Coulomb term (needed with ``coulomb``).
        armature: :math:`a_m` per joint [kg·m²] (default none).
        offset: :math:`\\tau_0` per joint [N·m] (default none).

    Raises:
        DimensionError: A term without one value per joint.
    """

    def __init__(
        self,
        rigid: Parameterization,
        *,
        viscous: ArrayLike | None = None,
        coulomb: ArrayLike | None = None,
        smoothing: ArrayLike | None = None,
        armature: ArrayLike | None = None,
        offset: ArrayLike | None = None,
    ) -> None:
        check_parameterization(rigid)
        self.rigid = rigid
        self.names, self.nq, self.nv = tuple(rigid.names), rigid.nq, rigid.nv
        n = self.nv
        self.viscous, self.coulomb = (
            _per_joint("viscous", viscous, n),
            _per_joint("coulomb", coulomb, n),
        )
        self.smoothing = _per_joint("smoothing", smoothing, n, fill=1.0)
        self.armature, self.offset = (
            _per_joint("armature", armature, n),
            _per_joint("offset", offset, n),
        )
        for name in ("robot", "bodies"):
            if hasattr(rigid, name):
                setattr(self, name, getattr(rigid, name))
        split = getattr(rigid, "split", None)
        if split is not None:
            self.split = split
        self._inner = getattr(rigid, "known_torque", None)

    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """The rigid parameterisation's regressor."""
        return self.rigid(q, qdot, v, a)

    def known_torque(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> Any:
        """:math:`b(q, \\dot q, v, a)` (module docs), plus the inner parameterisation's."""
        tau = self.viscous * v + self.coulomb * np.tanh(v / self.smoothing)
        tau = tau + self.armature * a + self.offset
        if self._inner is not None:
            tau = tau + self._inner(q, qdot, v, a)
        return tau

    def true_parameters(self, robot: Any) -> FloatArray:
        """The rigid parameterisation's (the known terms are not parameters)."""
        return self.rigid.true_parameters(robot)


def _per_joint(name: str, value: ArrayLike | None, n: int, fill: float = 0.0) -> FloatArray:
    if value is None:
        return np.full(n, fill)
    array = np.asarray(value, dtype=float)
    if array.shape != (n,):
        raise DimensionError(name, (n,), array.shape)
    return array.copy()
