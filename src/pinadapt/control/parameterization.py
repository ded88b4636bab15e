r"""Linear parameterisations :math:`Y(q, \dot q, v, a)\,\theta` the controller adapts in.

The Slotine–Li controller needs only a regressor that is linear in constant parameters.
Three are provided:

- :class:`BaseParameterization`: the Pinocchio base regressor :math:`Y_b` (identifiable,
  minimal; the usual choice),
- :class:`StandardParameterization`: the full standard regressor (10 per body; redundant),
- :class:`UserBasisParameterization`: the base regressor in a user's own basis
  :math:`\theta_u = T \theta_b` (e.g. the published :math:`a_1 \dots a_4` of a 2-link arm).

Each also maps a Pinocchio robot's true inertias to its own coordinates
(:meth:`~Parameterization.true_parameters`), so that runs can log :math:`\theta_{true}` and the
Lyapunov function in the coordinates of :math:`\hat\theta`.

The rotor inertia of each joint (the model's armature, ``Robot.armature``; an MJCF's
``armature``) adds :math:`\mathrm{diag}(a_m)\,\ddot q` to the torque and has no column in the
rigid-body regressor. Where the model has one, :class:`BaseParameterization`,
:class:`StandardParameterization` and :class:`UserBasisParameterization` are affine,
:math:`Y\theta + a_m \odot a` (``known_torque``), so that :math:`Y \theta_{true}` plus the known
term is ``pin.rnea`` of the model, armature included (:class:`~pinadapt.ArmatureParameterization`
adapts the armature instead).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray
from ..exceptions import DimensionError, InvalidValueError, UnknownNameError
from ..model.base_parameters import BaseParameters
from ..model.momentum import (  # the momentum regressors are part of the interface
    MomentumRegressor,
    MomentumRegressors,
    standard_momentum_regressors,
)
from ..model.regressor import SlotineLiRegressor
from ..model.robot import Robot
from .symbolic_form import JointSpaceForm


@runtime_checkable
class Parameterization(Protocol):
    """A regressor linear in constant parameters, :math:`Y \\theta = M a + C(q, \\dot q) v + g`.

    Implementations may also offer:

    - ``split(q, x, y, a)``, the same regressor from :math:`x = (\\dot q + v)/2` and
      :math:`y = (\\dot q - v)/2`; the controller then uses it to save vector operations on its
      hot path (see :class:`BaseParameterization`);
    - ``known_torque(q, qdot, v, a)``, the torque of a part of the arm whose inertias are known
      (the parameterisation is then affine, :math:`Y \\theta + b`, e.g. only a payload
      adapted, or the model's armature :math:`a_m \\odot a`); the controller adds it to
      :math:`Y \\hat\\theta`; ``known_armature``, the armature it includes (what
      :class:`~pinadapt.ArmatureParameterization` takes out when it adapts the armature);
    - ``bodies``, a tuple of ``(name, slice)``: parameterisations whose parameters are whole
      rigid bodies (10 standard parameters each, Pinocchio's order) name them, so that
      physically consistent laws (``bregman``) and consistency checks can find them.
    - ``momentum_regressors(q, qdot)``, the regressors of the momentum form
      :math:`\\tau = \\dot p - C^T \\dot q + g` (:class:`MomentumRegressors`), exactly; the
      composite law filters them (without it, it takes :math:`\\dot M \\dot q` by a central
      difference of the regressor).

    ``true_parameters`` is optional at run time: without it (or where it fails) a run logs no
    :math:`\\theta_{true}` and no Lyapunov function, and warns once.
    """

    @property
    def names(self) -> tuple[str, ...]:
        """One name per parameter."""
        ...

    @property
    def nq(self) -> int:
        """Configuration size the regressor takes."""
        ...

    @property
    def nv(self) -> int:
        """Number of joints (rows of the regressor)."""
        ...

    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """The ``nv`` x ``len(names)`` regressor."""
        ...

    def true_parameters(self, robot: Robot) -> FloatArray:
        """The parameters of ``robot`` (its true inertias) in these coordinates."""
        ...


def joint_names_of(parameterization: Parameterization) -> tuple[str, ...]:
    """The joint names of ``parameterization``'s robot; ``joint1`` … ``jointN`` without one."""
    robot = getattr(parameterization, "robot", None)
    if robot is not None:
        return tuple(robot.joint_names)
    return tuple(f"joint{i + 1}" for i in range(int(parameterization.nv)))


#: What a parameterisation must have at run time.
REQUIRED = ("names", "nq", "nv", "__call__")


def check_parameterization(parameterization: object) -> None:
    """Check that ``parameterization`` has what the controller calls.

    Raises:
        InvalidValueError: An attribute or method is missing (they are listed).
    """
    missing = [name for name in REQUIRED if not hasattr(parameterization, name)]
    if missing:
        raise InvalidValueError(
            "parameterization",
            f"{type(parameterization).__name__} lacks {', '.join(missing)} (a parameterisation"
            f" needs {', '.join(REQUIRED)}; see pinadapt.Parameterization)",
        )


class _KnownArmature:
    """The model's armature as the known part of a rigid-body parameterisation.

    Sets ``known_torque`` (:math:`a_m \\odot a`) only where the model has an armature, so that
    arms without one keep a linear parameterisation.
    """

    #: Its ``known_torque`` is the armature term alone.
    known_torque_is_armature = True

    def _set_armature(self, robot: Robot) -> None:
        #: The model's armature [kg·m², kg]: its torque is known, not adapted.
        self.known_armature = robot.armature
        if np.any(self.known_armature):
            self.known_torque = self._armature_torque

    def _armature_torque(
        self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray
    ) -> FloatArray:
        """:math:`a_m \\odot a`: the model's rotor inertias at the reference acceleration."""
        return np.asarray(self.known_armature * a)


class StandardParameterization(_KnownArmature):
    """The full standard regressor of ``robot`` (10 parameters per body).

    Affine in the model's armature where it has one (see the module docs).

    Args:
        robot: The controller's model of the arm (kinematics and armature; its inertias are
            not used).
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.names = robot.parameter_names
        self.nq, self.nv = robot.nq, robot.nv
        #: Each body's name and the slice of its 10 standard parameters.
        self.bodies: tuple[tuple[str, slice], ...] = tuple(
            (name, slice(10 * i, 10 * i + 10)) for i, name in enumerate(robot.body_names)
        )
        self._set_armature(robot)
        self._momentum = MomentumRegressor(robot.model)

    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """:math:`Y(q, \\dot q, v, a)`, ``nv`` x ``10·nbodies``."""
        return self.robot.regressor(q, qdot, v, a)

    def momentum_regressors(self, q: FloatArray, qdot: FloatArray) -> MomentumRegressors:
        """:math:`Y_p` and :math:`Y_r = Y_g - Y_T` (:mod:`pinadapt.model.momentum`)."""
        return standard_momentum_regressors(self._momentum, q, qdot)

    def true_parameters(self, robot: Robot) -> FloatArray:
        """:math:`\\pi` of ``robot``."""
        return robot.standard_parameters().values

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`): the symbolic regressor."""
        return _symbolic_regressor(self.robot, range(10 * self.robot.n_bodies))


class BaseParameterization(_KnownArmature):
    """The base regressor :math:`Y_b` of ``robot``, with :math:`\\theta_b = K \\pi`.

    Affine in the model's armature where it has one (see the module docs).

    Args:
        robot: The controller's model of the arm (kinematics and armature; its inertias are
            not used).
        base: Its base parameters; computed with defaults when omitted.
    """

    def __init__(self, robot: Robot, base: BaseParameters | None = None) -> None:
        self.robot = robot
        self.base = base if base is not None else BaseParameters.from_robot(robot)
        self.names = self.base.names
        self.nq, self.nv = robot.nq, robot.nv
        self._columns = np.asarray(self.base.independent, dtype=np.intp)
        self._regressor = SlotineLiRegressor(robot.model)
        self._set_armature(robot)
        self._momentum = MomentumRegressor(robot.model)

    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """:math:`Y_b(q, \\dot q, v, a)`, ``nv`` x ``rank``."""
        return self._regressor(q, qdot, v, a).take(self._columns, axis=1)

    def momentum_regressors(self, q: FloatArray, qdot: FloatArray) -> MomentumRegressors:
        """The standard :class:`MomentumRegressors`' base columns (as :math:`Y_b`)."""
        full = standard_momentum_regressors(self._momentum, q, qdot)
        columns = self._columns
        return MomentumRegressors(
            full.momentum.take(columns, axis=1), full.rest.take(columns, axis=1)
        )

    def split(self, q: FloatArray, x: FloatArray, y: FloatArray, a: FloatArray) -> FloatArray:
        """:math:`Y_b` from :math:`x = (\\dot q + v)/2`, :math:`y = (\\dot q - v)/2` (no checks)."""
        return self._regressor.split(q, x, y, a).take(self._columns, axis=1)

    def true_parameters(self, robot: Robot) -> FloatArray:
        """:math:`\\theta_b = K \\pi` of ``robot``."""
        return self.base.from_standard(robot.standard_parameters().values)

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`): the symbolic :math:`Y_b`."""
        return _symbolic_regressor(self.robot, self.base.independent)


class _SymbolicRegressor(JointSpaceForm):
    """The regressor's columns ``columns`` as CasADi expressions (compiled forms).

    With the model's armature it has ``known_torque`` (:math:`a_m \\odot a`), as the numeric
    parameterisation.
    """

    def __init__(self, robot: Robot, columns: Sequence[int]) -> None:
        from ..model.symbolic import symbolic_arm

        self.arm = symbolic_arm(robot)
        self.columns = list(columns)
        self.continuous = self.arm.continuous
        armature = robot.armature
        if np.any(armature):
            self.known_torque = lambda q, qdot, v, a: _times(armature, a)

    def split(self, q: Any, x: Any, y: Any, a: Any) -> Any:
        """:math:`Y` from :math:`x = (\\dot q + v)/2`, :math:`y = (\\dot q - v)/2`."""
        return self.arm.regressor(q, x, y, a)[:, self.columns]

    def __call__(self, q: Any, qdot: Any, v: Any, a: Any) -> Any:
        """:math:`Y(q, \\dot q, v, a)`."""
        return self.split(q, 0.5 * (qdot + v), 0.5 * (qdot - v), a)

    def products(self, q: Any, x: Any, y: Any, a: Any, theta: Any, s: Any) -> Any:
        """:math:`(Y\\theta, Y^T s)` of :meth:`split`'s :math:`Y`, in O(n), without forming it.

        :math:`\\theta` sits in the standard parameters' ``columns`` (the others zero), so
        :math:`Y\\theta` is the full regressor times that vector.
        """
        import casadi as ca

        pi = ca.SX.zeros(10 * self.arm.nb)
        for k, column in enumerate(self.columns):
            pi[column] = theta[k]
        tau, gradient = self.arm.regressor_products(q, x, y, a, pi, s)
        return tau, gradient[self.columns]

    def momentum(self, q: Any, qdot: Any) -> tuple[Any, Any]:
        """:math:`[Y_p \\mid 0]` and :math:`[Y_g - Y_T \\mid 0]` of :meth:`momentum_regressors`."""
        import casadi as ca

        from ..model.symbolic import standard_momentum

        Y_p, Y_r = standard_momentum(self.arm, q, qdot)
        zero = ca.SX.zeros(qdot.shape[0], 1)
        return ca.horzcat(Y_p[:, self.columns], zero), ca.horzcat(Y_r[:, self.columns], zero)


def _times(values: FloatArray, vector: Any) -> Any:
    """``values ⊙ vector`` for numbers ``values`` and a CasADi ``vector``."""
    import casadi as ca

    return ca.vertcat(*[float(v) * vector[i] for i, v in enumerate(values)])


def _symbolic_regressor(
    robot: Robot, columns: Sequence[int]
) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
    from ..model.symbolic import symbolic_arm

    known = bool(np.any(robot.armature))  # the armature is in the arm's key
    columns_key = tuple(int(c) for c in columns)
    key = ("slotine_li_regressor", symbolic_arm(robot).key(), columns_key, known)
    return key, np.zeros(0), lambda P: _SymbolicRegressor(robot, columns)


#: What ``--adapt`` may name: which parameters the controller adapts.
ADAPT = ("base", "standard", "payload")


def make_parameterization(
    adapt: str, robot: Robot, *, payload_link: str | None = None, base: BaseParameters | None = None
) -> Parameterization:
    """The parameterisation called ``adapt`` for ``robot``.

    Args:
        adapt: ``"base"`` (the identifiable base parameters), ``"standard"`` (10 per link) or
            ``"payload"`` (only an unknown payload's 10 parameters; the arm is known).
        robot: The controller's model of the arm.
        payload_link: Link or frame carrying the payload (``"payload"`` only).
        base: Precomputed base parameters (``"base"`` only).

    Raises:
        UnknownNameError: ``adapt`` is not one of :data:`ADAPT`.
        InvalidValueError: ``"payload"`` without a link.
    """
    if adapt == "base":
        return BaseParameterization(robot, base)
    if adapt == "standard":
        return StandardParameterization(robot)
    if adapt == "payload":
        if payload_link is None:
            raise InvalidValueError("adapt", "'payload' needs the payload's link (payload_link)")
        from .payload_parameterization import PayloadParameterization

        return PayloadParameterization(robot, payload_link)
    raise UnknownNameError("adaptation target (--adapt)", adapt, ADAPT)


class UserBasisParameterization:
    """The base regressor in a user's basis :math:`\\theta_u = T \\theta_b` of the base parameters.

    With :math:`T` invertible, :math:`Y_b \\theta_b = (Y_b T^{-1}) \\theta_u`, so the
    controller adapts :math:`\\hat\\theta_u` directly, and :math:`\\Gamma`, the bounds, the
    logged :math:`\\hat\\theta`, :math:`\\theta_{true}` and the plots are all in the user's
    coordinates.

    Args:
        base: The base parameterisation of the arm.
        basis: Either :math:`T` (``rank`` x ``rank``, invertible), or a linear function of
            the standard parameters :math:`\\pi` (a vector of ``10·nbodies``) returning the
            ``rank`` user parameters; it is turned into :math:`T` with
            :meth:`BaseParameters.express`.
        names: One name per user parameter (default ``a1``, ``a2``, ...).
        units: One unit per user parameter, for plots (default unknown).

    Raises:
        DimensionError: ``T`` or the function's output has the wrong size.
        InvalidValueError: ``T`` is singular, or the function is not linear.
        NotIdentifiableError: A user parameter is not a combination of the base parameters.
    """

    def __init__(
        self,
        base: BaseParameterization,
        basis: ArrayLike | Callable[[FloatArray], ArrayLike],
        *,
        names: Sequence[str] | None = None,
        units: Sequence[str] | None = None,
    ) -> None:
        rank = len(base.names)
        T = _basis_matrix(base.base, basis) if callable(basis) else np.array(basis, dtype=float)
        if T.shape != (rank, rank):
            raise DimensionError("basis T", (rank, rank), T.shape)
        if not np.all(np.isfinite(T)) or np.linalg.cond(T) > 1e12:
            raise InvalidValueError("basis T", "must be finite and invertible")
        self.base, self.T = base, T
        self.T_inv = np.linalg.inv(T)
        self.names = tuple(names) if names is not None else tuple(f"a{i + 1}" for i in range(rank))
        if len(self.names) != rank:
            raise DimensionError("names", (rank,), (len(self.names),))
        if units is not None and len(units) != rank:
            raise DimensionError("units", (rank,), (len(units),))
        self.units = tuple(units) if units is not None else ("",) * rank
        self.robot = base.robot
        self.nq, self.nv = base.nq, base.nv
        self.known_armature = base.known_armature
        self.known_torque_is_armature = True
        known = getattr(base, "known_torque", None)
        if known is not None:  # the model's armature
            self.known_torque = known

    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """:math:`Y_b T^{-1}`, ``nv`` x ``rank``."""
        return self.base(q, qdot, v, a) @ self.T_inv

    def split(self, q: FloatArray, x: FloatArray, y: FloatArray, a: FloatArray) -> FloatArray:
        """:math:`Y_b T^{-1}` from :math:`x = (\\dot q + v)/2`, :math:`y = (\\dot q - v)/2`."""
        return self.base.split(q, x, y, a) @ self.T_inv

    def momentum_regressors(self, q: FloatArray, qdot: FloatArray) -> MomentumRegressors:
        """The base :class:`MomentumRegressors` times :math:`T^{-1}`."""
        base = self.base.momentum_regressors(q, qdot)
        return MomentumRegressors(base.momentum @ self.T_inv, base.rest @ self.T_inv)

    def true_parameters(self, robot: Robot) -> FloatArray:
        """:math:`\\theta_u = T \\theta_b` of ``robot``."""
        return self.T @ self.base.true_parameters(robot)

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form: the base regressor's, with :math:`T^{-1}` as values."""
        key, values, build = self.base.symbolic()
        size, rank = np.asarray(values).size, len(self.names)

        def make(P: Any) -> Any:
            return _SymbolicUserBasis(build(P[:size]), P[size:], rank)

        return ("user_basis", key, rank), np.concatenate((values, self.T_inv.ravel())), make

    def from_base(self, theta_b: ArrayLike) -> FloatArray:
        """User parameters of base parameters: :math:`T \\theta_b`."""
        return self.T @ np.asarray(theta_b, dtype=float)

    def to_base(self, theta_u: ArrayLike) -> FloatArray:
        """Base parameters of user parameters: :math:`T^{-1} \\theta_u`."""
        return self.T_inv @ np.asarray(theta_u, dtype=float)


def _basis_matrix(base: BaseParameters, function: Callable[[FloatArray], ArrayLike]) -> FloatArray:
    """:math:`T` with :math:`f(\\pi) = T \\theta_b`, for a linear ``function`` f of :math:`\\pi`."""
    p = base.n_standard
    L = np.column_stack([np.asarray(function(column), dtype=float) for column in np.eye(p)])
    if L.ndim != 2:
        raise DimensionError("basis function output", (len(base.names),), L.shape[:1])
    probe = np.random.default_rng(0).standard_normal(p)
    value = np.asarray(function(probe), dtype=float)
    scale = float(np.linalg.norm(L)) * float(np.linalg.norm(probe)) + 1e-300
    if value.shape != L.shape[:1] or float(np.linalg.norm(value - L @ probe)) > 1e-9 * scale:
        raise InvalidValueError("basis function", "must be linear in the standard parameters")
    return base.express(L)


class _SymbolicUserBasis:
    """:math:`Y_b T^{-1}` as CasADi expressions: the base form's products, mapped."""

    def __init__(self, base: Any, T_inv: Any, rank: int) -> None:
        import casadi as ca

        self.base, self.continuous = base, base.continuous
        self.T_inv = ca.reshape(T_inv, rank, rank).T  # row-major values
        known = getattr(base, "known_torque", None)
        if known is not None:
            self.known_torque = known
        self.error, self.difference = base.error, base.difference

    def products(self, q: Any, x: Any, y: Any, a: Any, theta: Any, s: Any) -> Any:
        """:math:`(Y_b T^{-1}\\theta, T^{-T} Y_b^T s)`."""
        import casadi as ca

        tau, gradient = self.base.products(q, x, y, a, ca.mtimes(self.T_inv, theta), s)
        return tau, ca.mtimes(self.T_inv.T, gradient)

    def momentum(self, q: Any, qdot: Any) -> tuple[Any, Any]:
        """The base form's, times :math:`T^{-1}` (no known part)."""
        import casadi as ca

        Y_p, Y_r = self.base.momentum(q, qdot)
        rank = self.T_inv.shape[0]
        zero = ca.SX.zeros(qdot.shape[0], 1)
        return (
            ca.horzcat(ca.mtimes(Y_p[:, :rank], self.T_inv), zero),
            ca.horzcat(ca.mtimes(Y_r[:, :rank], self.T_inv), zero),
        )
