r"""Adapting only a payload: the arm's model is known, the 10 parameters of what it carries are not.

The payload is a rigid body fixed to a link or frame :math:`F` (e.g. ``panda_link8``, a frame
placed in its joint by :math:`{}^{j}T_F = [R, p; 0, 1]`). Its standard parameters
:math:`\theta = (m, m c, I_O)` are taken in :math:`F`'s coordinates (centre of mass :math:`c`
[m] and inertia about :math:`F`'s origin [kg·m²] in :math:`F`'s axes). Moved to the joint's
coordinates they are :math:`\pi_j = A\theta`, with :math:`A` the linear map of the congruence
:math:`J \mapsto T J T^T` of the pseudo-inertia (:mod:`pinadapt.model.pseudo_inertia`), and
they add to the joint's body. So the dynamics are affine in :math:`\theta`:

.. math:: \tau = Y_j(q, \dot q, v, a)\, A\, \theta + Y(q, \dot q, v, a)\, \pi_{arm},

:math:`Y_j` the 10 columns of the standard regressor that belong to the joint's body and
:math:`b = Y \pi_{arm}` (:meth:`PayloadParameterization.known_torque`) the nominal arm's torque.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_positive_float, as_vector
from ..exceptions import InvalidValueError
from ..model.momentum import MomentumRegressor, MomentumRegressors, standard_momentum_regressors
from ..model.pseudo_inertia import (
    PSEUDO_INERTIA_BASIS,
    inertia_matrix,
    standard_from_pseudo_inertia,
)
from ..model.regressor import SlotineLiRegressor
from ..model.robot import PARAMETER_SUFFIXES, Robot
from .symbolic_form import JointSpaceForm

#: Mass [kg] of the default prior: a light body, so that the estimate is learned, not given.
PRIOR_MASS = 0.1
#: Radius [m] of the default prior's sphere (about a hand-held object).
PRIOR_RADIUS = 0.1


class PayloadEstimate(NamedTuple):
    """A payload in physical units, in the frame it is fixed to.

    Attributes:
        mass: Mass [kg].
        com: Centre of mass [m] (NaN for a zero mass).
        inertia: Inertia about the centre of mass [kg·m²] (not checked: an estimate of a
            law that ignores physics need not be positive semidefinite).
    """

    mass: float
    com: FloatArray
    inertia: FloatArray

    def as_dict(self) -> dict[str, object]:
        """JSON-ready (lists)."""
        return {"mass": self.mass, "com": self.com.tolist(), "inertia": self.inertia.tolist()}


class PayloadParameterization:
    """The 10 standard parameters of a payload fixed at ``link``; the rest of the arm is known.

    Args:
        robot: The arm's model (its inertias are the known part).
        link: The link or frame carrying the payload (see :attr:`Robot.payload_frames`).

    Raises:
        UnknownLinkError: No such moving link or frame (the message lists them).
    """

    def __init__(self, robot: Robot, link: str) -> None:
        joint, placement = robot.frame_placement(link)
        self.robot, self.link = robot, link
        self.names = tuple(f"{link}.payload.{suffix}" for suffix in PARAMETER_SUFFIXES)
        self.nq, self.nv = robot.nq, robot.nv
        #: The adapted body, for laws that need whole bodies (e.g. ``bregman``).
        self.bodies: tuple[tuple[str, slice], ...] = ((f"payload at {link}", slice(0, 10)),)
        self._columns = slice(10 * (joint - 1), 10 * joint)
        T = placement.homogeneous
        self.A = standard_from_pseudo_inertia(T @ PSEUDO_INERTIA_BASIS @ T.T).T
        self._A_inv = np.linalg.inv(self.A)
        self._nominal = robot.standard_parameters().values
        self._regressor = SlotineLiRegressor(robot.model)
        self._momentum = MomentumRegressor(robot.model)
        self._model = robot.model
        self._data = robot.model.createData()
        self._model0 = pin.Model(robot.model)
        self._model0.gravity = pin.Motion.Zero()
        self._data0 = self._model0.createData()
        self._zero = np.zeros(robot.nv)
        #: The model's armature, which :meth:`known_torque` includes (``pin.rnea`` does).
        self.known_armature = robot.armature

    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """:math:`Y_j A`, ``nv`` x 10."""
        return np.asarray(self._regressor(q, qdot, v, a)[:, self._columns] @ self.A)

    def split(self, q: FloatArray, x: FloatArray, y: FloatArray, a: FloatArray) -> FloatArray:
        """:math:`Y_j A` from :math:`x = (\\dot q + v)/2`, :math:`y = (\\dot q - v)/2`."""
        return np.asarray(self._regressor.split(q, x, y, a)[:, self._columns] @ self.A)

    def known_torque(
        self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray
    ) -> FloatArray:
        """The nominal arm's :math:`M(q) a + C(q, \\dot q) v + g(q)`.

        Two ``pin.rnea`` passes, the construction of :mod:`pinadapt.model.regressor`; the
        model's armature is in :math:`M` (``pin.rnea`` includes it).
        """
        x, y = 0.5 * (qdot + v), 0.5 * (qdot - v)
        tau = np.array(pin.rnea(self._model, self._data, q, x, a))
        return tau - pin.rnea(self._model0, self._data0, q, y, self._zero)

    def momentum_regressors(self, q: FloatArray, qdot: FloatArray) -> MomentumRegressors:
        """:math:`Y_{p,j} A` and :math:`Y_{r,j} A`, with the nominal arm's part as known terms."""
        full = standard_momentum_regressors(self._momentum, q, qdot)
        columns, nominal = self._columns, self._nominal
        return MomentumRegressors(
            full.momentum[:, columns] @ self.A,
            full.rest[:, columns] @ self.A,
            full.momentum @ nominal,
            full.rest @ nominal,
        )

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Any]:
        """The compiled form: the joint's columns of the symbolic regressor times :math:`A`.

        :math:`A` and the nominal arm's parameters are runtime values (one compiled form per
        arm and joint); the known torque is the nominal arm's symbolic RNEA, twice, as
        :meth:`known_torque`.
        """
        from ..model.symbolic import symbolic_arm

        arm = symbolic_arm(self.robot)
        values = np.concatenate((self.A.ravel(), self._nominal))
        key = ("payload", arm.key(), self._columns.start // 10)
        return key, values, lambda P: _SymbolicPayload(self.robot, self._columns.start // 10, P)

    def to_joint(self, theta: ArrayLike) -> FloatArray:
        """The payload's parameters in its joint's coordinates, :math:`A \\theta`."""
        return np.asarray(self.A @ as_vector("payload parameters", theta, 10))

    def true_parameters(self, robot: Robot) -> FloatArray:
        """The payload ``robot`` carries beyond the nominal arm, in the frame's coordinates.

        Raises:
            InvalidValueError: ``robot`` differs from the nominal arm elsewhere than in the
                payload's body (it cannot be expressed by a payload there).
        """
        values = robot.standard_parameters().values
        if values.shape != self._nominal.shape:
            raise InvalidValueError("robot", "has a different number of bodies than the model")
        change = values - self._nominal
        outside = change.copy()
        outside[self._columns] = 0.0
        if np.max(np.abs(outside)) > 1e-9 * (1.0 + float(np.max(np.abs(values)))):
            raise InvalidValueError(
                "robot", f"differs from the nominal arm elsewhere than at '{self.link}'"
            )
        return np.asarray(self._A_inv @ change[self._columns])

    def default_prior(self) -> FloatArray:
        """The documented starting estimate (physically consistent).

        A uniform solid sphere of :data:`PRIOR_MASS` [kg] and :data:`PRIOR_RADIUS` [m] centred
        on the frame's origin.
        """
        return sphere(PRIOR_MASS, PRIOR_RADIUS)

    def physical(self, theta: ArrayLike) -> PayloadEstimate:
        """Mass [kg], centre of mass [m] and inertia about it [kg·m²] of parameters ``theta``."""
        return physical_body(as_vector("payload parameters", theta, 10))


def physical_body(theta: FloatArray) -> PayloadEstimate:
    """Mass, centre of mass and inertia about it of one body's 10 standard parameters."""
    mass = float(theta[0])
    if mass == 0.0:
        return PayloadEstimate(0.0, np.full(3, np.nan), np.full((3, 3), np.nan))
    com = theta[1:4] / mass
    inertia_origin = inertia_matrix(theta)
    # Parallel axes: I_O = I_C + m (|c|² 1 - c cᵀ).
    inertia = inertia_origin - mass * (float(com @ com) * np.eye(3) - np.outer(com, com))
    return PayloadEstimate(mass, com, inertia)


def sphere(mass: float, radius: float, center: ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
    """Standard parameters of a uniform solid sphere (:math:`I_C = \\tfrac25 m r^2 \\mathbf 1`).

    Args:
        mass: [kg], > 0.
        radius: [m], > 0.
        center: Its centre in the frame [m].
    """
    m = as_positive_float("mass", mass)
    r = as_positive_float("radius", radius)
    c = as_vector("center", center, 3)
    inertia = 0.4 * m * r * r * np.eye(3) + m * (float(c @ c) * np.eye(3) - np.outer(c, c))
    rows, cols = (0, 0, 1, 0, 1, 2), (0, 1, 1, 2, 2, 2)
    return np.array([m, *(m * c), *inertia[rows, cols]])


class _SymbolicPayload(JointSpaceForm):
    """:math:`Y_j A` and the nominal arm's torque as CasADi expressions."""

    def __init__(self, robot: Robot, body: int, P: Any) -> None:
        import casadi as ca

        from ..model.symbolic import symbolic_arm

        self.arm = symbolic_arm(robot)
        self.body, self.continuous = body, self.arm.continuous
        self.A = ca.reshape(P[:100], 10, 10).T  # row-major values
        self.nominal = P[100:]

    def products(self, q: Any, x: Any, y: Any, a: Any, theta: Any, s: Any) -> Any:
        """:math:`(Y_j A\\theta, A^T Y_j^T s)`."""
        import casadi as ca

        pi = ca.SX.zeros(10 * self.arm.nb)
        pi[10 * self.body : 10 * self.body + 10] = ca.mtimes(self.A, theta)
        tau, gradient = self.arm.regressor_products(q, x, y, a, pi, s)
        return tau, ca.mtimes(self.A.T, gradient[10 * self.body : 10 * self.body + 10])

    def known_torque(self, q: Any, qdot: Any, v: Any, a: Any) -> Any:
        """The nominal arm's :math:`M a + C v + g` (two RNEA passes, armature included)."""
        import casadi as ca

        x, y = 0.5 * (qdot + v), 0.5 * (qdot - v)
        zero = ca.SX.zeros(qdot.shape[0])
        return self.arm.rnea(q, x, a, self.nominal) - self.arm.rnea(
            q, y, zero, self.nominal, gravity=False
        )

    def momentum(self, q: Any, qdot: Any) -> tuple[Any, Any]:
        """:math:`[Y_{p,j} A \\mid Y_p \\pi_{arm}]` and :math:`[Y_{r,j} A \\mid Y_r \\pi_{arm}]`."""
        import casadi as ca

        from ..model.symbolic import standard_momentum

        Y_p, Y_r = standard_momentum(self.arm, q, qdot)
        cut = slice(10 * self.body, 10 * self.body + 10)
        return (
            ca.horzcat(ca.mtimes(Y_p[:, cut], self.A), ca.mtimes(Y_p, self.nominal)),
            ca.horzcat(ca.mtimes(Y_r[:, cut], self.A), ca.mtimes(Y_r, self.nominal)),
        )
