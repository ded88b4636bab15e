r"""Rotor inertia (armature): a parameterisation that adapts one per joint.

A geared motor's rotor spins :math:`G` times faster than its joint, so its inertia
:math:`I_r` reaches the joint as :math:`G^2 I_r`, the joint's *armature* :math:`a_i` [kg·m²]:
it adds :math:`\mathrm{diag}(a)\,\ddot q` to the joint torques (the rotors' gyroscopic coupling
is neglected, as MuJoCo and Pinocchio do; Spong, "Modeling and control of elastic joint
robots", J. Dyn. Sys., Meas., Control 109(4), 1987), so that the dynamics stay linear in it:

.. math:: \tau = Y(q, \dot q, \dot q_r, \ddot q_r)\,\theta + \mathrm{diag}(\ddot q_r)\, a.

:class:`ArmatureParameterization` appends that column per joint to any parameterisation,
evaluated at the *reference* acceleration :math:`\ddot q_r` as the rest of the Slotine–Li
regressor (J.-J. E. Slotine and W. Li, "On the adaptive control of robot manipulators",
Int. J. Robotics Research 6(3), 1987): the armature is one more inertia in :math:`M`, so
:math:`\tfrac12 s^T M s` with :math:`M` including it keeps :math:`\dot V \le -s^T K_D s`. A
rotor inertia is not negative: give these parameters a lower bound of 0 in the controller's
box (:func:`armature_bounds`). The model's own armature, which the rigid parameterisation
adds as a known torque (``known_torque``), is then adapted instead of known.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_spd_matrix
from .parameterization import Parameterization, check_parameterization, joint_names_of


class ArmatureParameterization:
    """A parameterisation with one armature column :math:`\\mathrm{diag}(a)` per joint appended.

    Parameters (after the inner ones): ``<joint>.armature`` [kg·m², kg] for every joint.

    Args:
        rigid: The rigid-body parameterisation (e.g. ``BaseParameterization``; a
            ``FrictionParameterization`` wraps this one, not the other way round).
    """

    def __init__(self, rigid: Parameterization) -> None:
        check_parameterization(rigid)
        self.rigid = rigid
        self.nq, self.nv = rigid.nq, rigid.nv
        if getattr(rigid, "robot", None) is not None:
            self.robot = rigid.robot  # type: ignore[attr-defined]
        joints = self.joint_names = joint_names_of(rigid)
        self.names = tuple(rigid.names) + tuple(f"{j}.armature" for j in joints)
        self.n_rigid = len(rigid.names)
        bodies = getattr(rigid, "bodies", None)
        if bodies is not None:
            self.bodies = bodies
        #: The armature in the controller's torque is this one's estimate: none is known.
        self.known_armature = np.zeros(self.nv)
        self._inner_known = getattr(rigid, "known_torque", None)
        self._inner_armature = np.asarray(getattr(rigid, "known_armature", self.known_armature))
        if self._inner_known is not None and not getattr(rigid, "known_torque_is_armature", False):
            self.known_torque = self._known_torque  # e.g. a payload's nominal arm
        if getattr(rigid, "split", None) is not None:
            self.split = self._split

    def _columns(self, Y: FloatArray, a: FloatArray) -> FloatArray:
        n = self.nv
        out = np.zeros((n, Y.shape[1] + n))
        out[:, : Y.shape[1]] = Y
        diagonal = np.arange(n)
        out[diagonal, Y.shape[1] + diagonal] = a
        return out

    def __call__(self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """:math:`[Y\\ \\ \\mathrm{diag}(a)]`."""
        return self._columns(np.asarray(self.rigid(q, qdot, v, a)), np.asarray(a, dtype=float))

    def _split(self, q: FloatArray, x: FloatArray, y: FloatArray, a: FloatArray) -> FloatArray:
        """The same from :math:`x = (\\dot q + v)/2`, :math:`y = (\\dot q - v)/2`."""
        return self._columns(self.rigid.split(q, x, y, a), a)  # type: ignore[attr-defined]

    def _known_torque(
        self, q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray
    ) -> FloatArray:
        """The rigid parameterisation's known torque without the model's armature."""
        inner = self._inner_known(q, qdot, v, a)  # type: ignore[misc]
        return np.asarray(inner - self._inner_armature * a)

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Any]:
        """The compiled form: the rigid part's, with the armature columns.

        Without a compiled momentum form: the composite law takes this parameterisation's
        momentum regressors by a central difference (not compiled).
        """
        from .compiled import not_compiled

        reason = not_compiled("parameterization", self.rigid)
        if reason is not None:
            raise NotImplementedError(reason)
        key, values, build = self.rigid.symbolic()  # type: ignore[attr-defined]
        own_known = getattr(self, "known_torque", None) is not None
        inner = self._inner_armature.copy()

        def make(P: Any) -> Any:
            return _SymbolicArmature(build(P), self.n_rigid, own_known, inner)

        return ("armature", key, self.n_rigid, own_known, inner.tobytes()), values, make

    def true_parameters(self, robot: Any) -> FloatArray:
        """The rigid part of ``robot`` and its armature (``robot.armature``)."""
        rigid = np.asarray(self.rigid.true_parameters(robot), dtype=float)
        return np.concatenate((rigid, np.asarray(robot.armature, dtype=float)))


def armature_bounds(
    parameterization: ArmatureParameterization, lower: ArrayLike, upper: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """The box of the rigid parameters extended by :math:`0 \\le a < \\infty` for the armature."""
    n = parameterization.nv
    low = np.concatenate((np.asarray(lower, dtype=float), np.zeros(n)))
    high = np.concatenate((np.asarray(upper, dtype=float), np.full(n, np.inf)))
    return low, high


def armature_gains(accelerations: ArrayLike, K_D: ArrayLike) -> FloatArray:
    """Adaptation gains :math:`1 / \\overline{(Y_a^T K_D^{-1} Y_a)_{jj}}` of the armature columns.

    As the friction columns' gains of :func:`pinadapt.with_loop`: each joint's gain is the
    inverse of its mean :math:`\\ddot q_{r,j}^2 / K_{D,jj}` along the motion (rows of
    ``accelerations``, e.g. the desired :math:`\\ddot q_d` sampled over a period), floored
    at 1 % of the largest so that a joint that hardly accelerates is not given a huge gain.
    """
    samples = np.atleast_2d(np.asarray(accelerations, dtype=float))
    n = samples.shape[1]
    K_D_inv = np.diag(np.linalg.inv(as_spd_matrix("K_D", K_D, n)))
    excitation = np.mean(samples * samples, axis=0) * K_D_inv
    return np.asarray(1.0 / np.maximum(excitation, 1e-2 * float(np.max(excitation)) + 1e-300))


class _SymbolicArmature:
    """:math:`[Y\\ \\mathrm{diag}(a)]` as CasADi expressions."""

    def __init__(self, rigid: Any, n_rigid: int, known: bool, inner: FloatArray) -> None:
        self.rigid, self.n_rigid, self.inner = rigid, n_rigid, inner
        self.continuous = getattr(rigid, "continuous", False)
        for name in ("error", "difference"):
            if hasattr(rigid, name):
                setattr(self, name, getattr(rigid, name))
        if known:
            self.known_torque = self._known_torque

    def products(self, q: Any, x: Any, y: Any, a: Any, theta: Any, s: Any) -> Any:
        """The rigid products plus :math:`a_m \\odot a` (:math:`\\theta`'s armature part)."""
        import casadi as ca

        from .compiled import form_products

        k = self.n_rigid
        tau, gradient = form_products(self.rigid, q, x, y, a, theta[:k], s)
        return tau + theta[k:] * a, ca.vertcat(gradient, s * a)

    def _known_torque(self, q: Any, qdot: Any, v: Any, a: Any) -> Any:
        """The rigid part's known torque without the model's armature."""
        import casadi as ca

        inner = self.rigid.known_torque(q, qdot, v, a)
        return inner - ca.vertcat(*[float(m) * a[i] for i, m in enumerate(self.inner)])
