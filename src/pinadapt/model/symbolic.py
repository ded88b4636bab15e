r"""Symbolic rigid-body dynamics of a Pinocchio model, in CasADi (for the compiled backend).

The ``pin`` wheel has no CasADi bindings, so the algorithms are written here from the
model's kinematic tree (joint placements, axes, parents) in Pinocchio's conventions: local
joint frames, spatial motion :math:`(v, \omega)` linear part first, standard parameters
:math:`\pi` (10 per body) in Pinocchio's order.

- :meth:`SymbolicArm.rnea`: recursive Newton–Euler inverse dynamics (Luh, Walker and Paul,
  1980; Featherstone, *Rigid Body Dynamics Algorithms*, 2008, §5.3).
- :meth:`SymbolicArm.aba`: the articulated-body algorithm, :math:`O(n)` forward dynamics
  (Featherstone 1983; 2008, §7.3).
- :meth:`SymbolicArm.regressor`: the exact Slotine–Li regressor
  :math:`Y = Y_{rnea}(q, x, a) - Y^0_{rnea}(q, y, 0)` with :math:`x = (\dot q + v)/2`,
  :math:`y = (\dot q - v)/2` (see :mod:`pinadapt.model.regressor`; Atkeson, An and
  Hollerbach, 1986, for the body regressor).
- :meth:`SymbolicArm.integrate`, :meth:`SymbolicArm.difference`: ``pin.integrate`` and
  ``pin.difference`` (continuous joints on the unit circle, with Pinocchio's first-order
  renormalisation).
- :func:`standard_momentum`: the momentum regressors of the standard parameters (the
  composite law's filtered regressor), exact derivatives of the kinetic energy.

Inertias are either the model's (numeric constants) or a symbolic :math:`\pi`, so that one
compiled function serves every payload segment; so is the joints' armature (rotor inertia,
``model.armature``), which ``rnea``, ``aba`` and ``kinetic_energy`` include as Pinocchio's
algorithms do (it adds to the diagonal of :math:`M`; the regressor has no armature column).
Importing this module imports CasADi.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np
import pinocchio as pin

SX = ca.SX


def _cross(a: Any) -> Any:
    """The 3 x 3 matrix :math:`[a]_\\times` (``a`` a 3-vector)."""
    return ca.vertcat(
        ca.horzcat(0, -a[2], a[1]),
        ca.horzcat(a[2], 0, -a[0]),
        ca.horzcat(-a[1], a[0], 0),
    )


def _axis_rotation(axis: np.ndarray, c: Any, s: Any) -> Any:
    """Rotation by angle (cos ``c``, sin ``s``) about the unit ``axis`` (exact for x, y, z)."""
    for k in range(3):
        if abs(axis[k]) == 1.0 and np.count_nonzero(axis) == 1:
            sign = float(axis[k])
            i, j = (k + 1) % 3, (k + 2) % 3
            R = SX.eye(3)
            R[i, i], R[j, j] = c, c
            R[i, j], R[j, i] = -sign * s, sign * s
            return R
    u = np.asarray(axis, dtype=float).reshape(3, 1)
    return c * ca.DM(np.eye(3)) + (1 - c) * ca.DM(u @ u.T) + s * _cross(ca.DM(u))


def _rotate_symmetric(R: Any, S: Any) -> Any:
    """:math:`R S R^T` of a symmetric ``S``, computing each distinct entry once."""
    RS = ca.mtimes(R, S)
    out = SX.zeros(3, 3)
    for r in range(3):
        for c in range(r, 3):
            value = ca.dot(RS[r, :].T, R[c, :].T)
            out[r, c] = value
            out[c, r] = value
    return out


def _inertia_matrix(pi: Any) -> Any:
    """The 6 x 6 spatial inertia of standard parameters ``pi`` (m, m·c, inertia at origin)."""
    m, h = pi[0], ca.vertcat(pi[1], pi[2], pi[3])
    Ibar = ca.vertcat(
        ca.horzcat(pi[4], pi[5], pi[7]),
        ca.horzcat(pi[5], pi[6], pi[8]),
        ca.horzcat(pi[7], pi[8], pi[9]),
    )
    H = _cross(h)
    return ca.vertcat(ca.horzcat(m * SX.eye(3), -H), ca.horzcat(H, Ibar))


def _motion_cross(v: Any, m: Any) -> Any:
    """:math:`v \\times m` for spatial motions (linear part first)."""
    lin, ang = v[:3], v[3:]
    return ca.vertcat(ca.cross(ang, m[:3]) + ca.cross(lin, m[3:]), ca.cross(ang, m[3:]))


def _force_cross(v: Any, f: Any) -> Any:
    """:math:`v \\times^* f` for a spatial motion and a force (linear part first)."""
    lin, ang = v[:3], v[3:]
    return ca.vertcat(ca.cross(ang, f[:3]), ca.cross(ang, f[3:]) + ca.cross(lin, f[:3]))


class _Transform:
    """A placement :math:`{}^{\\lambda}M_i = (R, p)` of a joint frame in its parent's."""

    def __init__(self, R: Any, p: Any) -> None:
        self.R, self.p = R, p

    def act_inv_motion(self, m: Any) -> Any:
        """A parent-frame motion expressed in the child frame."""
        Rt = self.R.T
        ang = m[3:]
        return ca.vertcat(ca.mtimes(Rt, m[:3] - ca.cross(self.p, ang)), ca.mtimes(Rt, ang))

    def act_force(self, f: Any) -> Any:
        """A child-frame force (6 x k) expressed in the parent frame."""
        lin = ca.mtimes(self.R, f[:3, :])
        ang = ca.mtimes(self.R, f[3:, :])
        cols = [ang[:, k] + ca.cross(self.p, lin[:, k]) for k in range(f.shape[1])]
        return ca.vertcat(lin, ca.horzcat(*cols))

    def act_inertia(self, inertia: Any) -> Any:
        """A child-frame 6 x 6 (articulated) inertia in the parent frame, :math:`X^T I X`.

        Blockwise with :math:`I = [[A, B], [B^T, C]]` (A, C symmetric), rotated blocks
        :math:`A' = R A R^T` etc. and :math:`P = [p]_\\times`:
        :math:`[[A', B' - A'P], [\\cdot, C' + P B' - B'^T P - P A' P]]`, only the upper
        triangles of the symmetric blocks computed (Featherstone 2008, §2.13).
        """
        R = self.R
        A, B, C = inertia[:3, :3], inertia[:3, 3:], inertia[3:, 3:]
        A1 = _rotate_symmetric(R, A)
        C1 = _rotate_symmetric(R, C)
        B1 = ca.mtimes(ca.mtimes(R, B), R.T)
        P = _cross(self.p)
        AP = ca.mtimes(A1, P)
        top = B1 - AP
        BP = ca.mtimes(B1.T, P)
        lower = SX.zeros(3, 3)
        for r in range(3):
            for c in range(r, 3):
                # (P B')_rc - (B'^T P)_rc - (P A' P)_rc; P A' P = -(A'P)^T P... computed directly
                value = C1[r, c]
                value = value + ca.dot(P[r, :].T, B1[:, c]) - BP[r, c]
                value = value - ca.dot(P[r, :].T, AP[:, c])
                lower[r, c] = value
                lower[c, r] = value
        return ca.vertcat(ca.horzcat(A1, top), ca.horzcat(top.T, lower))

    def motion_matrix(self) -> Any:
        """The 6 x 6 matrix of :meth:`act_inv_motion`."""
        Rt = self.R.T
        return ca.vertcat(
            ca.horzcat(Rt, -ca.mtimes(Rt, _cross(self.p))), ca.horzcat(SX.zeros(3, 3), Rt)
        )


def symbolic_arm(robot: Any) -> SymbolicArm:
    """The :class:`SymbolicArm` of ``robot.model``, built once per robot (kept on it)."""
    arm = getattr(robot, "_symbolic_arm", None)
    if arm is None or arm[0] is not robot.model:
        arm = (robot.model, SymbolicArm(robot.model))
        robot._symbolic_arm = arm
    return arm[1]


class SymbolicArm:
    """CasADi expressions of a fixed-base Pinocchio model's dynamics.

    Args:
        model: A model with revolute (aligned or not), continuous and prismatic joints.

    Raises:
        ValueError: A joint of another kind (``Robot`` refuses those earlier).
    """

    def __init__(self, model: pin.Model) -> None:
        self.nq, self.nv = int(model.nq), int(model.nv)
        self.nb = int(model.njoints) - 1
        self.parents = [int(model.parents[j]) for j in range(1, model.njoints)]
        self.kinds: list[str] = []
        self.axes: list[np.ndarray] = []
        self.idx_q: list[int] = []
        self.idx_v: list[int] = []
        self.placements: list[tuple[np.ndarray, np.ndarray]] = []
        for j in range(1, model.njoints):
            joint = model.joints[j]
            name = joint.shortname()
            S = np.array(joint.createData().S).reshape(6)
            if name.startswith(("JointModelRUB", "JointModelRevoluteUnbounded")):
                kind, axis = "continuous", S[3:]
            elif name.startswith(("JointModelR", "JointModelRevolute")):
                kind, axis = "revolute", S[3:]
            elif name.startswith(("JointModelP", "JointModelPrismatic")):
                kind, axis = "prismatic", S[:3]
            else:
                raise ValueError(f"joint type {name} is not supported symbolically")
            self.kinds.append(kind)
            self.axes.append(np.array(axis, dtype=float))
            self.idx_q.append(int(joint.idx_q))
            self.idx_v.append(int(joint.idx_v))
            M = model.jointPlacements[j]
            self.placements.append((np.array(M.rotation), np.array(M.translation)))
        self.gravity = np.array(model.gravity.linear, dtype=float)
        self.parameters = np.concatenate(
            [np.asarray(i.toDynamicParameters()) for i in list(model.inertias)[1:]]
        )
        self.armature = np.array(model.armature, dtype=float)
        self.continuous = "continuous" in self.kinds

    def key(self) -> tuple[Any, ...]:
        """Everything the expressions depend on besides the inertias (for caching).

        The model's armature is part of it: it is the default of ``rnea``, ``aba`` and
        ``kinetic_energy``.
        """
        return (
            tuple(self.kinds),
            tuple(self.parents),
            tuple(tuple(a.round(17).tolist()) for a in self.axes),
            tuple((R.tobytes(), p.tobytes()) for R, p in self.placements),
            self.gravity.tobytes(),
            self.armature.tobytes(),
        )

    def _armature(self, armature: Any | None) -> Any:
        """The armature to use: the given one (symbolic or numeric), else the model's."""
        if armature is None or isinstance(armature, (np.ndarray, list, tuple)):
            values = self.armature if armature is None else armature
            return [float(value) for value in values]  # numbers, not NumPy scalars, meet SX
        return armature

    # ------------------------------------------------------------------ kinematics
    def _subspace(self, i: int) -> Any:
        axis = self.axes[i]
        zero = np.zeros(3)
        S = (
            np.concatenate((zero, axis))
            if self.kinds[i] != "prismatic"
            else np.concatenate((axis, zero))
        )
        return ca.DM(S)

    def transforms(self, q: Any) -> list[_Transform]:
        """:math:`{}^{\\lambda(i)}M_i(q)` of each joint."""
        out = []
        for i in range(self.nb):
            Rp, pp = self.placements[i]
            kind, axis, iq = self.kinds[i], self.axes[i], self.idx_q[i]
            if kind == "prismatic":
                R = ca.DM(Rp)
                p = ca.DM(pp) + ca.mtimes(ca.DM(Rp), ca.DM(axis) * q[iq])
            else:
                if kind == "continuous":
                    c, s = q[iq], q[iq + 1]
                else:
                    c, s = ca.cos(q[iq]), ca.sin(q[iq])
                R = ca.mtimes(ca.DM(Rp), _axis_rotation(axis, c, s))
                p = ca.DM(pp)
            out.append(_Transform(R, p))
        return out

    def _inertias(self, pi: Any | None) -> list[Any]:
        values = self.parameters if pi is None else pi
        return [_inertia_matrix(values[10 * i : 10 * i + 10]) for i in range(self.nb)]

    def _velocities(self, X: list[_Transform], qdot: Any) -> tuple[list[Any], list[Any]]:
        """Body velocities and joint velocities :math:`S_i \\dot q_i` (local frames)."""
        v: list[Any] = []
        vj: list[Any] = []
        for i in range(self.nb):
            joint = self._subspace(i) * qdot[self.idx_v[i]]
            parent = self.parents[i]
            vi = joint if parent == 0 else X[i].act_inv_motion(v[parent - 1]) + joint
            v.append(vi)
            vj.append(joint)
        return v, vj

    def _base_acceleration(self, gravity: bool) -> Any:
        g = -self.gravity if gravity else np.zeros(3)
        return ca.DM(np.concatenate((g, np.zeros(3))))

    # ------------------------------------------------------------------ dynamics
    def rnea(
        self,
        q: Any,
        qdot: Any,
        qddot: Any,
        pi: Any | None = None,
        *,
        gravity: bool = True,
        armature: Any | None = None,
    ) -> Any:
        """Inverse dynamics :math:`\\tau = M \\ddot q + C \\dot q + g` (``pin.rnea``).

        ``armature`` (default the model's) adds :math:`\\mathrm{armature} \\odot \\ddot q`.
        """
        X = self.transforms(q)
        v, vj = self._velocities(X, qdot)
        inertias = self._inertias(pi)
        base = self._base_acceleration(gravity)
        a: list[Any] = []
        f: list[Any] = []
        for i in range(self.nb):
            parent = self.parents[i]
            ap = base if parent == 0 else a[parent - 1]
            ai = (
                X[i].act_inv_motion(ap)
                + self._subspace(i) * qddot[self.idx_v[i]]
                + _motion_cross(v[i], vj[i])
            )
            a.append(ai)
            Iv = ca.mtimes(inertias[i], v[i])
            f.append(ca.mtimes(inertias[i], ai) + _force_cross(v[i], Iv))
        tau = self._backward(X, f)
        rotor = self._armature(armature)
        return tau + ca.vertcat(*[rotor[k] * qddot[k] for k in range(self.nv)])

    def _backward(self, X: list[_Transform], f: list[Any]) -> Any:
        """RNEA's backward pass: the joint torques of body wrenches ``f`` (``f`` is consumed).

        :math:`\\tau_i = S_i^T f_i`, each wrench added to its parent's from the tip inwards.
        """
        tau = [SX(0)] * self.nv
        for i in reversed(range(self.nb)):
            tau[self.idx_v[i]] = ca.dot(self._subspace(i), f[i])
            parent = self.parents[i]
            if parent:
                f[parent - 1] = f[parent - 1] + X[i].act_force(f[i])
        return ca.vertcat(*tau)

    def aba(
        self, q: Any, qdot: Any, tau: Any, pi: Any | None = None, armature: Any | None = None
    ) -> Any:
        """Forward dynamics :math:`\\ddot q = M^{-1}(\\tau - C \\dot q - g)` (``pin.aba``).

        :math:`M` includes ``armature`` (default the model's), added to each joint's
        :math:`D_i = S_i^T U_i`, as Pinocchio's ABA does.
        """
        rotor = self._armature(armature)
        X = self.transforms(q)
        v, vj = self._velocities(X, qdot)
        IA = self._inertias(pi)
        c = [_motion_cross(v[i], vj[i]) for i in range(self.nb)]
        pA = [_force_cross(v[i], ca.mtimes(IA[i], v[i])) for i in range(self.nb)]
        U: list[Any] = [None] * self.nb
        D: list[Any] = [None] * self.nb
        u: list[Any] = [None] * self.nb
        for i in reversed(range(self.nb)):
            S = self._subspace(i)
            U[i] = ca.mtimes(IA[i], S)
            D[i] = ca.dot(S, U[i]) + rotor[self.idx_v[i]]
            u[i] = tau[self.idx_v[i]] - ca.dot(S, pA[i])
            parent = self.parents[i]
            if parent:
                scaled = U[i] / D[i]
                Ia = SX.zeros(6, 6)
                for row in range(6):
                    for col in range(row, 6):
                        Ia[row, col] = IA[i][row, col] - U[i][row] * scaled[col]
                        Ia[col, row] = Ia[row, col]
                pa = pA[i] + ca.mtimes(Ia, c[i]) + scaled * u[i]
                IA[parent - 1] = IA[parent - 1] + X[i].act_inertia(Ia)
                pA[parent - 1] = pA[parent - 1] + X[i].act_force(pa)
        base = self._base_acceleration(True)
        a: list[Any] = []
        qddot = [SX(0)] * self.nv
        for i in range(self.nb):
            parent = self.parents[i]
            ap = base if parent == 0 else a[parent - 1]
            ai = X[i].act_inv_motion(ap) + c[i]
            acc = (u[i] - ca.dot(U[i], ai)) / D[i]
            qddot[self.idx_v[i]] = acc
            a.append(ai + self._subspace(i) * acc)
        return ca.vertcat(*qddot)

    def kinetic_energy(
        self, q: Any, qdot: Any, pi: Any | None = None, armature: Any | None = None
    ) -> Any:
        """:math:`\\tfrac12 \\dot q^T M(q) \\dot q` (``pin.computeKineticEnergy``).

        :math:`M` includes ``armature`` (default the model's).
        """
        rotor = self._armature(armature)
        X = self.transforms(q)
        v, _ = self._velocities(X, qdot)
        inertias = self._inertias(pi)
        energy = SX(0)
        for i in range(self.nb):
            energy = energy + ca.dot(v[i], ca.mtimes(inertias[i], v[i]))
        for k in range(self.nv):
            energy = energy + rotor[k] * qdot[k] * qdot[k]
        return 0.5 * energy

    def _blocks(self, q: Any, x: Any, y: Any, a: Any) -> tuple[list[_Transform], list[Any]]:
        """The transforms and each body's 6 x 10 regressor block :math:`B_j`.

        :math:`B_j \\pi_j` is body :math:`j`'s wrench in its own frame, from :math:`x` and
        :math:`y` as in :meth:`regressor`.
        """
        X = self.transforms(q)
        vx, vjx = self._velocities(X, x)
        vy, vjy = self._velocities(X, y)
        base = self._base_acceleration(True)
        ax: list[Any] = []
        ay: list[Any] = []
        blocks = []
        for i in range(self.nb):
            parent = self.parents[i]
            apx = base if parent == 0 else ax[parent - 1]
            axi = (
                X[i].act_inv_motion(apx)
                + self._subspace(i) * a[self.idx_v[i]]
                + _motion_cross(vx[i], vjx[i])
            )
            ayi = _motion_cross(vy[i], vjy[i])
            if parent:
                ayi = X[i].act_inv_motion(ay[parent - 1]) + ayi
            ax.append(axi)
            ay.append(ayi)
            blocks.append(_body_regressor(vx[i], axi) - _body_regressor(vy[i], ayi))
        return X, blocks

    def regressor(self, q: Any, x: Any, y: Any, a: Any) -> Any:
        """The Slotine–Li regressor from :math:`x = (\\dot q + v)/2`, :math:`y = (\\dot q - v)/2`.

        :math:`Y(q, \\dot q, v, a)\\,\\pi = M a + C(q, \\dot q) v + g`, ``nv`` x ``10·nb``.
        """
        X, blocks = self._blocks(q, x, y, a)
        # Y[i, body j] = S_i^T X_{i<-j}^* B_j = (X_{j<-i} S_i)^T B_j: each ancestor's axis is
        # carried down to body j (one motion transform per pair) rather than the 6 x 10 block
        # up to every ancestor.
        Y = SX.zeros(self.nv, 10 * self.nb)
        axes: list[dict[int, Any]] = []
        for j in range(self.nb):
            parent = self.parents[j]
            inherited = {} if parent == 0 else axes[parent - 1]
            here = {i: X[j].act_inv_motion(m) for i, m in inherited.items()}
            here[j] = self._subspace(j)
            axes.append(here)
            for i, axis in here.items():
                Y[self.idx_v[i], 10 * j : 10 * j + 10] = ca.mtimes(axis.T, blocks[j])
        return Y

    def regressor_products(self, q: Any, x: Any, y: Any, a: Any, pi: Any, s: Any) -> Any:
        """:math:`(Y \\pi, Y^T s)` for :meth:`regressor`'s :math:`Y`, in O(n), without forming it.

        :math:`Y\\pi` is the backward pass of the recursive Newton–Euler algorithm on the body
        wrenches :math:`B_j \\pi_j`; the block of body :math:`j` in :math:`Y^T s` is
        :math:`B_j^T w_j`, where :math:`w_j = \\sum_{i \\preceq j} X_{j \\leftarrow i} S_i s_i`
        is the forward (velocity-like) pass of :math:`s` (Featherstone, *Rigid Body Dynamics
        Algorithms*, 2008, ch. 5; the same products as :meth:`regressor` term by term).
        """
        X, blocks = self._blocks(q, x, y, a)
        torque = self._backward(
            X, [ca.mtimes(blocks[j], pi[10 * j : 10 * j + 10]) for j in range(self.nb)]
        )
        w: list[Any] = []
        gradient = []
        for j in range(self.nb):
            parent = self.parents[j]
            wj = self._subspace(j) * s[self.idx_v[j]]
            if parent:
                wj = X[j].act_inv_motion(w[parent - 1]) + wj
            w.append(wj)
            gradient.append(ca.mtimes(blocks[j].T, wj))
        return torque, ca.vertcat(*gradient)

    # ------------------------------------------------------------------ configurations
    def integrate(self, q: Any, dq: Any) -> Any:
        """``pin.integrate(model, q, dq)``."""
        if not self.continuous:
            return q + dq
        out: list[Any] = [None] * self.nq
        for i in range(self.nb):
            iq, iv = self.idx_q[i], self.idx_v[i]
            if self.kinds[i] == "continuous":
                c0, s0, w = q[iq], q[iq + 1], dq[iv]
                cw, sw = ca.cos(w), ca.sin(w)
                c1, s1 = cw * c0 - sw * s0, sw * c0 + cw * s0
                scale = (3 - (c1 * c1 + s1 * s1)) / 2
                out[iq], out[iq + 1] = c1 * scale, s1 * scale
            else:
                out[iq] = q[iq] + dq[iv]
        return ca.vertcat(*out)

    def difference(self, q0: Any, q1: Any) -> Any:
        """``pin.difference(model, q0, q1)``: the displacement from ``q0`` to ``q1``."""
        if not self.continuous:
            return q1 - q0
        out: list[Any] = [None] * self.nv
        for i in range(self.nb):
            iq, iv = self.idx_q[i], self.idx_v[i]
            if self.kinds[i] == "continuous":
                c0, s0, c1, s1 = q0[iq], q0[iq + 1], q1[iq], q1[iq + 1]
                out[iv] = ca.atan2(c0 * s1 - s0 * c1, c0 * c1 + s0 * s1)
            else:
                out[iv] = q1[iq] - q0[iq]
        return ca.vertcat(*out)

    def configuration(self, angles: Any) -> Any:
        """The configuration of joint coordinates (``pin.integrate`` from neutral)."""
        if not self.continuous:
            return angles
        neutral = []
        for i in range(self.nb):
            neutral += [1.0, 0.0] if self.kinds[i] == "continuous" else [0.0]
        return self.integrate(ca.DM(neutral), angles)

    def angles(self, q: Any) -> Any:
        """Joint coordinates of a configuration (``pin.difference`` from neutral)."""
        if not self.continuous:
            return q
        out: list[Any] = [None] * self.nv
        for i in range(self.nb):
            iq, iv = self.idx_q[i], self.idx_v[i]
            out[iv] = ca.atan2(q[iq + 1], q[iq]) if self.kinds[i] == "continuous" else q[iq]
        return ca.vertcat(*out)


def _body_regressor(v: Any, a: Any) -> Any:
    """The 6 x 10 matrix :math:`B` with :math:`I(\\pi) a + v \\times^* I(\\pi) v = B \\pi`."""
    columns = []
    for k in range(10):
        unit = np.zeros(10)
        unit[k] = 1.0
        inertia = _inertia_matrix(ca.DM(unit))
        columns.append(ca.mtimes(inertia, a) + _force_cross(v, ca.mtimes(inertia, v)))
    return ca.horzcat(*columns)


def standard_momentum(arm: Any, q: Any, qdot: Any) -> tuple[Any, Any]:
    """:math:`(Y_p, Y_g - Y_T)` of the standard parameters, symbolically (``nv`` x ``10·nb``).

    :math:`Y_p\\pi = \\partial T/\\partial \\dot q`, :math:`Y_T\\pi = \\partial T/\\partial q`
    (along each joint's tangent, through ``integrate``) of :math:`T = \\tfrac12 \\dot q^T
    M \\dot q` without the armature, and :math:`Y_g\\pi` the torque at rest
    (:mod:`pinadapt.model.momentum`): exact derivatives of expressions linear in :math:`\\pi`.
    """
    import casadi as ca

    SX = ca.SX
    n, nb = arm.nv, arm.nb
    pi, delta, u = SX.sym("pi", 10 * nb), SX.sym("delta", n), SX.sym("u", n)
    zeros = [0.0] * n
    energy = arm.kinetic_energy(arm.integrate(q, delta), u, pi, zeros)
    Y_p = ca.jacobian(ca.gradient(energy, u), pi)
    Y_T = ca.jacobian(ca.gradient(energy, delta), pi)
    Y_g = ca.jacobian(arm.rnea(q, SX.zeros(n), SX.zeros(n), pi, armature=zeros), pi)
    Y_p, Y_T = ca.substitute([Y_p, Y_T], [u, delta], [qdot, SX.zeros(n)])
    return Y_p, Y_g - Y_T
