r"""Joint friction: the smoothed model, and a parameterisation that adapts it.

Each joint :math:`i` has viscous and Coulomb friction,

.. math:: \tau_{f,i}(\dot q_i) = F_{v,i}\, \dot q_i + F_{c,i} \tanh(\dot q_i / v_s),

the sign function of Coulomb friction smoothed by :math:`\tanh` with the velocity scale
:math:`v_s` [rad/s, m/s] (:data:`DEFAULT_SMOOTHING`; within 1 % of :math:`F_c\,\mathrm{sgn}`
for :math:`|\dot q| > 2.65\, v_s`), so that the dynamics stay smooth for RK4.

:class:`FrictionParameterization` appends two columns per joint to any parameterisation,
evaluated at the *reference* velocity :math:`\dot q_r` (argument ``v``), as Slotine and Li do
for every velocity-dependent term (J.-J. E. Slotine and W. Li, "Adaptive manipulator control:
a case study", IEEE Trans. Automatic Control 33(11), 1988):

.. math:: Y_f(\dot q_r) = [\,\mathrm{diag}(\dot q_r)\ \ \mathrm{diag}(\tanh(\dot q_r / v_s))\,].

This keeps the controller linear in :math:`(F_v, F_c)` and the proof intact: the true friction
at :math:`\dot q = \dot q_r + s` differs from :math:`Y_f\theta_f` by
:math:`F_v s + F_c(\tanh(\dot q/v_s) - \tanh(\dot q_r/v_s))`, which has the sign of
:math:`s` joint by joint (tanh is increasing), so for :math:`F_v, F_c \ge 0` it only adds
damping: :math:`\dot V \le -s^T K_D s` still holds. It also keeps measured-velocity noise out
of the friction compensation (:math:`\dot q_r` depends on positions only). The columns come
after the base-parameter reduction of the rigid-body part and are independent of it (no
rigid-body column is odd in the velocity alone), so all of them are kept.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_positive_float, as_vector
from ..exceptions import InvalidValueError
from .parameterization import (
    MomentumRegressors,
    Parameterization,
    check_parameterization,
    joint_names_of,
)

#: :math:`v_s` [rad/s, m/s] of the smoothed Coulomb term by default.
DEFAULT_SMOOTHING = 0.01


def friction_torque(
    qdot: FloatArray, viscous: FloatArray, coulomb: FloatArray, smoothing: float
) -> FloatArray:
    """:math:`F_v \\dot q + F_c \\tanh(\\dot q / v_s)` [N·m, N]."""
    return np.asarray(viscous * qdot + coulomb * np.tanh(qdot / smoothing))


def as_friction(value: ArrayLike, n: int, name: str) -> FloatArray:
    """Friction coefficients, one non-negative finite value per joint."""
    array = as_vector(name, value, n)
    if np.any(array < 0.0):
        raise InvalidValueError(name, f"must be >= 0, got {array.tolist()}")
    return array


class FrictionParameterization:
    """A parameterisation with viscous and Coulomb friction columns appended.

    Parameters (after the inner ones): ``<joint>.viscous`` for every joint, then
    ``<joint>.coulomb`` for every joint.

    Args:
        rigid: The rigid-body parameterisation (e.g. ``BaseParameterization``).
        smoothing: :math:`v_s` [rad/s, m/s] of :math:`\\tanh(\\dot q_r / v_s)`; use the
            plant's.
    """

    def __init__(self, rigid: Parameterization, *, smoothing: float = DEFAULT_SMOOTHING) -> None:
        check_parameterization(rigid)
        self.rigid = rigid
        self.smoothing = as_positive_float("friction smoothing", smoothing)
        self.nq, self.nv = rigid.nq, rigid.nv
        if getattr(rigid, "robot", None) is not None:
            self.robot = rigid.robot  # type: ignore[attr-defined]
        joints = self.joint_names = joint_names_of(rigid)
        self.names = (
            tuple(rigid.names)
            + tuple(f"{j}.viscous" for j in joints)
            + tuple(f"{j}.coulomb" for j in joints)
        )
        self.n_rigid = len(rigid.names)
        known = getattr(rigid, "known_torque", None)
        if known is not None:
            self.known_torque = known
        for name in ("known_armature", "known_torque_is_armature"):
            if hasattr(rigid, name):
                setattr(self, name, getattr(rigid, name))
        if getattr(rigid, "split", None) is not None:
            self.split = self._split
        if getattr(rigid, "momentum_regressors", None) is not None:
            self.momentum_regressors = self._momentum_regressors

    def _columns(self, Y: FloatArray, v: FloatArray) -> FloatArray:
        n = self.nv
        out = np.zeros((n, Y.shape[1] + 2 * n))
        out[:, : Y.shape[1]] = Y
        diagonal = np.arange(n)
        out[diagonal, Y.shape[1] + diagonal] = v
        out[diagonal, Y.shape[1] + n + diagonal] = np.tanh(v / self.smoothing)
        return out

    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """:math:`[Y\\ \\ \\mathrm{diag}(v)\\ \\ \\mathrm{diag}(\\tanh(v/v_s))]`."""
        return self._columns(np.asarray(self.rigid(q, qdot, v, a)), np.asarray(v, dtype=float))

    def _split(self, q: FloatArray, x: FloatArray, y: FloatArray, a: FloatArray) -> FloatArray:
        """The same from :math:`x = (\\dot q + v)/2`, :math:`y = (\\dot q - v)/2`."""
        return self._columns(self.rigid.split(q, x, y, a), x - y)  # type: ignore[attr-defined]

    def _momentum_regressors(self, q: FloatArray, qdot: FloatArray) -> MomentumRegressors:
        """The rigid part's, with friction at :math:`\\dot q` in :math:`Y_r` (none in :math:`Y_p`).

        The momentum form holds the plant's friction :math:`F_v \\dot q + F_c
        \\tanh(\\dot q / v_s)`, at the measured velocity: the filtered prediction error
        compares the torque with the dynamics, not the controller's reference.
        """
        rigid = self.rigid.momentum_regressors(q, qdot)  # type: ignore[attr-defined]
        qdot = np.asarray(qdot, dtype=float)
        return MomentumRegressors(
            self._columns(rigid.momentum, np.zeros_like(qdot)),  # no friction columns
            self._columns(rigid.rest, qdot),
            rigid.momentum_known,
            rigid.rest_known,
        )

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Any]:
        """The compiled form: the rigid part's, with the friction columns (:math:`v_s` a value)."""
        from .compiled import not_compiled

        reason = not_compiled("parameterization", self.rigid)
        if reason is not None:
            raise NotImplementedError(reason)
        key, values, build = self.rigid.symbolic()  # type: ignore[attr-defined]
        size = np.asarray(values).size
        momentum = getattr(self.rigid, "momentum_regressors", None) is not None

        def make(P: Any) -> Any:
            return _SymbolicFriction(build(P[:size]), P[size], self.n_rigid, self.nv, momentum)

        key = ("friction", key, self.n_rigid, momentum)
        return key, np.concatenate((np.asarray(values, dtype=float), [self.smoothing])), make

    def true_parameters(
        self, robot: Any, friction: tuple[ArrayLike, ArrayLike] | None = None
    ) -> Any:
        """The rigid part of ``robot`` and its friction ``(viscous, coulomb)``.

        By default the robot's joint damping (``robot.damping``, which a
        :class:`~pinadapt.PinocchioPlant` applies) is its viscous friction, and it has no
        Coulomb friction.
        """
        rigid = np.asarray(self.rigid.true_parameters(robot), dtype=float)
        if friction is None:
            damping = getattr(robot, "damping", None)
            friction = (np.zeros(self.nv) if damping is None else damping, np.zeros(self.nv))
        viscous, coulomb = friction
        return np.concatenate(
            (
                rigid,
                as_friction(viscous, self.nv, "viscous"),
                as_friction(coulomb, self.nv, "coulomb"),
            )
        )


class _SymbolicFriction:
    """:math:`[Y\\ \\mathrm{diag}(v)\\ \\mathrm{diag}(\\tanh(v/v_s))]` as CasADi expressions."""

    def __init__(self, rigid: Any, smoothing: Any, n_rigid: int, n: int, momentum: bool) -> None:
        self.rigid, self.smoothing, self.n_rigid, self.n = rigid, smoothing, n_rigid, n
        self.continuous = getattr(rigid, "continuous", False)
        known = getattr(rigid, "known_torque", None)
        if known is not None:
            self.known_torque = known
        for name in ("error", "difference"):
            if hasattr(rigid, name):
                setattr(self, name, getattr(rigid, name))
        if momentum:
            self.momentum = self._momentum

    def products(self, q: Any, x: Any, y: Any, a: Any, theta: Any, s: Any) -> Any:
        """The rigid products plus :math:`F_v v + F_c \\tanh(v/v_s)`, :math:`v = x - y`."""
        import casadi as ca

        from .compiled import form_products

        k, n = self.n_rigid, self.n
        tau, gradient = form_products(self.rigid, q, x, y, a, theta[:k], s)
        v = x - y
        smooth = ca.tanh(v / self.smoothing)
        tau = tau + theta[k : k + n] * v + theta[k + n :] * smooth
        return tau, ca.vertcat(gradient, s * v, s * smooth)

    def _momentum(self, q: Any, qdot: Any) -> tuple[Any, Any]:
        """The rigid part's, with the friction at :math:`\\dot q` in :math:`Y_r` only."""
        import casadi as ca

        Y_p, Y_r = self.rigid.momentum(q, qdot)
        n, k = self.n, self.n_rigid
        zeros = ca.SX.zeros(n, 2 * n)
        friction = ca.horzcat(ca.diag(qdot), ca.diag(ca.tanh(qdot / self.smoothing)))
        return (
            ca.horzcat(Y_p[:, :k], zeros, Y_p[:, k]),
            ca.horzcat(Y_r[:, :k], friction, Y_r[:, k]),
        )
