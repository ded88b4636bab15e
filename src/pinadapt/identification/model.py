r"""The identification model: base parameters plus the named terms a real arm needs.

.. math::
   \tau = Y_b(q, \dot q, \ddot q)\,\theta_b
        + F_v \dot q + F_c \tanh(\dot q / v_s) + \tau_0 + I_a \ddot q ,

with :math:`\theta_b` the base parameters of
:meth:`BaseParameters.from_robot(robot) <pinadapt.BaseParameters.from_robot>` (the
controller's coordinates), and, each optional and diagonal (one value per joint): viscous
friction :math:`F_v` [N·m·s/rad], Coulomb friction :math:`F_c` [N·m] smoothed by
:math:`\tanh` with the velocity scale :math:`v_s` (default
:data:`~pinadapt.control.friction.DEFAULT_SMOOTHING`, as the controller and the friction
plant use; see :mod:`pinadapt.control.friction`), a torque offset :math:`\tau_0` [N·m]
(torque-sensor bias) and the armature :math:`I_a` [kg·m²] (rotor inertia through the gear,
a ``diag(q̈)`` column: Pinocchio's ``rnea`` includes ``model.armature`` but its
``computeJointTorqueRegressor`` has no such column). Parameters are named
``<joint>.viscous``, ``<joint>.coulomb``, ``<joint>.offset`` and ``<joint>.armature``.

A term whose column is a combination of the base columns at every state cannot be told
apart from them: the armature of a first joint with a fixed axis adds to that link's
:math:`I_{zz}`. Such terms are *absorbed* (:attr:`IdentificationModel.absorbed`): they are
not parameters, and their effect is inside the base parameters they combine into.

**Two signal paths.** *Acceleration*: the rows :math:`Y(q, \dot q, \ddot q)` at the
filtered signals, against the filtered torque. *Momentum* (the default, no acceleration at
all): with :math:`p = M(q)\dot q` and :math:`\dot M = C + C^T` the dynamics read
:math:`\tau = \dot p - C^T \dot q + g + \dots`, linear in the parameters through
:math:`Y_p \theta = M(q)\dot q + I_a \dot q` and
:math:`Y_r \theta = g - C^T \dot q + F_v \dot q + F_c \tanh(\dot q/v_s) + \tau_0`. Through
any linear filter :math:`F`, :math:`F[\tau] = \tfrac{d}{dt} F[Y_p]\,\theta + F[Y_r]\,\theta`:
the derivative acts on the smooth filtered regressor, never on a measured signal. This is
the filtered formulation of the composite law (J.-J. E. Slotine and W. Li, "Composite
adaptive control of robot manipulators", Automatica 25(4), 1989;
:mod:`pinadapt.control.adaptation.composite`), with the zero-phase filter of
:mod:`~pinadapt.identification.signals`; :math:`C^T\dot q = \dot M \dot q - C\dot q`, the
first term a central difference of :math:`M(q)u` along :math:`\dot q`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_vector
from ..control.friction import DEFAULT_SMOOTHING
from ..exceptions import InvalidValueError, UnknownNameError
from ..model.base_parameters import BaseParameters
from ..model.regressor import SlotineLiRegressor
from ..model.robot import Robot

#: The friction models ``identify`` accepts.
FRICTION = ("none", "viscous", "coulomb", "both")
#: The extra terms, in the order their parameters follow the base parameters.
TERMS = ("viscous", "coulomb", "offset", "armature")
#: Step [s] of the central difference that gives :math:`\dot M \dot q`'s regressor.
_DIFFERENCE_STEP = 1e-6
#: Relative residual below which an extra column counts as a combination of the others.
_ABSORBED = 1e-8


class IdentificationModel:
    """The regressor of the identification model (see the module docstring).

    It is also a :class:`~pinadapt.Parameterization`:
    :math:`[Y_b(q, \\dot q, v, a)\\ \\ \\mathrm{diag}(v)\\ \\ \\mathrm{diag}(\\tanh(v/v_s))
    \\ \\ I\\ \\ \\mathrm{diag}(a)]`, the friction at the reference velocity as in
    :class:`~pinadapt.FrictionParameterization`.

    Args:
        robot: The arm (its kinematics; its inertias are the prior).
        friction: ``"none"``, ``"viscous"``, ``"coulomb"`` or ``"both"``.
        offset: Add a torque offset per joint.
        armature: Add an armature (rotor inertia) per joint.
        smoothing: :math:`v_s` [rad/s, m/s]: one value or one per joint.
        base: The base parameters; default ``BaseParameters.from_robot(robot)``.

    Raises:
        UnknownNameError: An unknown friction model.
        InvalidValueError: A smoothing velocity that is not positive.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        friction: str = "none",
        offset: bool = False,
        armature: bool = False,
        smoothing: ArrayLike = DEFAULT_SMOOTHING,
        base: BaseParameters | None = None,
    ) -> None:
        if friction not in FRICTION:
            raise UnknownNameError("friction model", str(friction), FRICTION)
        self.robot = robot
        self.base = base if base is not None else BaseParameters.from_robot(robot)
        self.friction, self.offset, self.armature = friction, bool(offset), bool(armature)
        self.smoothing = as_vector("smoothing", smoothing, robot.nv)
        if np.any(self.smoothing <= 0.0):
            raise InvalidValueError("smoothing", f"must be > 0, got {self.smoothing.tolist()}")
        self.nq, self.nv = robot.nq, robot.nv
        self.joint_names = robot.joint_names
        wanted = {
            "viscous": friction in ("viscous", "both"),
            "coulomb": friction in ("coulomb", "both"),
            "offset": self.offset,
            "armature": self.armature,
        }
        candidates = [(kind, j) for kind in TERMS if wanted[kind] for j in range(robot.nv)]
        self.terms, self.absorbed = _split_absorbed(self, candidates)
        self.n_base = self.base.rank
        self.names: tuple[str, ...] = tuple(self.base.names) + tuple(
            f"{self.joint_names[j]}.{kind}" for kind, j in self.terms
        )
        self._columns = np.asarray(self.base.independent, dtype=np.intp)
        self._regressor = SlotineLiRegressor(robot.model)
        self._model = robot.model
        self._data = robot.model.createData()
        self._model0 = pin.Model(robot.model)
        self._model0.gravity = pin.Motion.Zero()
        self._data0 = self._model0.createData()

    # ------------------------------------------------------------------ Parameterization
    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """The ``nv`` x ``len(names)`` regressor at one state."""
        rigid = self._regressor(q, qdot, v, a).take(self._columns, axis=1)
        out = np.zeros((self.nv, len(self.names)))
        out[:, : self.n_base] = rigid
        extra = self.term_signals(np.asarray(v, float)[None], np.asarray(a, float)[None])
        for k, (_, j) in enumerate(self.terms):
            out[j, self.n_base + k] = extra[k][0]
        return out

    def true_parameters(self, robot: Robot) -> FloatArray:
        """The parameters of ``robot``: base parameters, no friction or offset, its armature.

        The armature is ``robot.model.armature``; an absorbed armature is added to the base
        parameters it joins.
        """
        theta = np.zeros(len(self.names))
        theta[: self.n_base] = self.base.from_standard(robot.standard_parameters().values)
        rotor = np.asarray(robot.model.armature, dtype=float)
        for name, coefficients in self.absorbed.items():
            joint, kind = name.rsplit(".", 1)
            if kind == "armature":
                theta += coefficients * rotor[self.joint_names.index(joint)]
        for k, (kind, j) in enumerate(self.terms):
            if kind == "armature":
                theta[self.n_base + k] = rotor[j]
        return theta

    # ------------------------------------------------------------------ rows
    def term_signals(self, qdot: FloatArray, qddot: FloatArray | None) -> list[FloatArray]:
        """Each extra column's value on its joint's row, per sample (acceleration path)."""
        out = []
        for kind, j in self.terms:
            if kind == "viscous":
                out.append(qdot[:, j])
            elif kind == "coulomb":
                out.append(np.tanh(qdot[:, j] / self.smoothing[j]))
            elif kind == "offset":
                out.append(np.ones(qdot.shape[0]))
            else:
                out.append(np.zeros(qdot.shape[0]) if qddot is None else qddot[:, j])
        return out

    def momentum_term_signals(self, qdot: FloatArray) -> list[tuple[FloatArray, FloatArray]]:
        """Each extra column's ``(Y_p, Y_r)`` value on its joint's row, per sample."""
        zero = np.zeros(qdot.shape[0])
        rest = self.term_signals(qdot, None)
        return [
            (qdot[:, j], zero) if kind == "armature" else (zero, r)
            for (kind, j), r in zip(self.terms, rest, strict=True)
        ]

    def rigid_rows(self, q: FloatArray, qdot: FloatArray, qddot: FloatArray) -> FloatArray:
        """:math:`Y_b(q_k, \\dot q_k, \\dot q_k, \\ddot q_k)`, ``samples x nv x n_base``."""
        out = np.empty((q.shape[0], self.nv, self.n_base))
        for k in range(q.shape[0]):
            full = pin.computeJointTorqueRegressor(
                self._model, self._data, self._configuration(q[k]), qdot[k], qddot[k]
            )
            out[k] = full.reshape(self.nv, -1).take(self._columns, axis=1)
        return out

    def rigid_momentum_rows(self, q: FloatArray, qdot: FloatArray) -> tuple[FloatArray, FloatArray]:
        """:math:`(Y_p, Y_r)` of the rigid body, each ``samples x nv x n_base``."""
        shape = (q.shape[0], self.nv, self.n_base)
        Y_p, Y_r = np.empty(shape), np.empty(shape)
        zero, h = np.zeros(self.nv), _DIFFERENCE_STEP
        m0, d0 = self._model0, self._data0
        for k in range(q.shape[0]):
            v = qdot[k]
            x = self._configuration(q[k])
            Y_p[k] = self._take(pin.computeJointTorqueRegressor(m0, d0, x, zero, v))
            rest = self._take(pin.computeJointTorqueRegressor(self._model, self._data, x, v, zero))
            ahead = self._take(
                pin.computeJointTorqueRegressor(m0, d0, self._configuration(q[k] + h * v), zero, v)
            )
            behind = self._take(
                pin.computeJointTorqueRegressor(m0, d0, self._configuration(q[k] - h * v), zero, v)
            )
            Y_r[k] = rest - (ahead - behind) / (2.0 * h)
        return Y_p, Y_r

    def rows(self, q: FloatArray, qdot: FloatArray, qddot: FloatArray) -> FloatArray:
        """The full rows :math:`[Y_b \\mid \\text{terms}]` at samples, ``samples x nv x p``."""
        out = np.zeros((q.shape[0], self.nv, len(self.names)))
        out[:, :, : self.n_base] = self.rigid_rows(q, qdot, qddot)
        for k, signal in enumerate(self.term_signals(qdot, qddot)):
            out[:, self.terms[k][1], self.n_base + k] = signal
        return out

    def torque(
        self, theta: ArrayLike, q: FloatArray, qdot: FloatArray, qddot: FloatArray
    ) -> FloatArray:
        """The model's torque at samples [N·m, N], ``samples x nv`` (in chunks, little memory)."""
        values = as_vector("theta", theta, len(self.names))
        out = np.empty((q.shape[0], self.nv))
        for start in range(0, q.shape[0], 4096):
            cut = slice(start, start + 4096)
            out[cut] = self.rows(q[cut], qdot[cut], qddot[cut]) @ values
        return out

    def _take(self, full: FloatArray) -> FloatArray:
        return np.asarray(full.reshape(self.nv, -1).take(self._columns, axis=1))

    def _configuration(self, angles: FloatArray) -> FloatArray:
        return angles if self.nq == self.nv else self.robot.configuration(angles)


def _split_absorbed(
    model: IdentificationModel, candidates: Sequence[tuple[str, int]]
) -> tuple[tuple[tuple[str, int], ...], dict[str, FloatArray]]:
    """The extra terms that are independent of the base columns (and of earlier terms).

    The others map to the coefficients (over the base parameters and the kept terms, in
    :attr:`IdentificationModel.names` order, with zeros for later terms) of the parameters
    they are absorbed into.
    """
    robot = model.robot
    rng = np.random.default_rng(0)
    samples = max(30, int(np.ceil(10 * (model.base.rank + len(candidates)) / robot.nv)))
    regressor = SlotineLiRegressor(robot.model)
    rows, states = [], []
    for _ in range(samples):
        angles = rng.uniform(-np.pi, np.pi, robot.nv)
        v, a = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
        full = regressor(robot.configuration(angles), v, v, a)
        rows.append(full[:, list(model.base.independent)])
        states.append((v, a))
    basis = np.vstack(rows)
    # An orthonormal basis of the kept columns, grown one column at a time (Gram-Schmidt,
    # twice for accuracy): each candidate costs two matrix-vector products, not a solve.
    Q = np.linalg.qr(basis)[0]
    kept: list[tuple[str, int]] = []
    absorbed: dict[str, FloatArray] = {}
    for kind, j in candidates:
        column = np.concatenate([_term_column(model, kind, j, v, a) for v, a in states])
        residual = column - Q @ (Q.T @ column)
        residual -= Q @ (Q.T @ residual)
        if np.linalg.norm(residual) < _ABSORBED * np.linalg.norm(column):
            coefficients = np.linalg.lstsq(basis, column, rcond=None)[0]
            full = np.zeros(model.base.rank + len(candidates))
            full[: coefficients.size] = np.where(np.abs(coefficients) > 1e-10, coefficients, 0.0)
            absorbed[f"{robot.joint_names[j]}.{kind}"] = full
        else:
            kept.append((kind, j))
            basis = np.column_stack((basis, column))
            Q = np.column_stack((Q, residual / np.linalg.norm(residual)))
    width = model.base.rank + len(kept)
    return tuple(kept), {name: c[:width] for name, c in absorbed.items()}


def _term_column(
    model: IdentificationModel, kind: str, j: int, v: FloatArray, a: FloatArray
) -> FloatArray:
    """An extra term's column (``nv`` rows) at one state."""
    column = np.zeros(model.robot.nv)
    value = {"viscous": v[j], "coulomb": np.tanh(v[j] / model.smoothing[j]), "offset": 1.0}
    column[j] = value.get(kind, a[j])
    return column
