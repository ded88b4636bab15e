r"""MuJoCo as the plant: the arm of a URDF or MJCF file, simulated by MuJoCo's own integrator.

:class:`MujocoPlant` is built from a :class:`~pinadapt.model.robot.Robot` (or a file, with
:meth:`MujocoPlant.from_file`): MuJoCo loads the robot's file, made the same arm as the robot's
Pinocchio model (:mod:`pinadapt.simulation.mujoco_model`: inertials from ``<inertial>``, one
motor per joint, the file's armature, damping and friction loss, contacts off by default), and
checked against it. Joints are in the robot's order whatever MuJoCo's (``qpos``/``qvel``
addresses are matched by name), and configurations are the robot's (a continuous joint's
angle is its (cos, sin) pair).

**Stepping.** :meth:`MujocoPlant.step` advances one step of ``dt`` from a given state under a
torque held over the step (``mj_step``; the loop calls it instead of its own RK4). The
integrator is an option:

- ``"rk4"`` (default): MuJoCo's classical 4th-order Runge–Kutta, with the control held over
  the step. It is the integrator of :class:`~pinadapt.PinocchioPlant`'s loop, so a Pinocchio
  and a MuJoCo plant of the same file agree to the integrator's round-off, and it is accurate
  at the controller's 1 kHz without needing a smaller step (``tests/test_mujoco_plant.py``:
  2 s of closed-loop Panda agree to 1e-6 rad).
- ``"euler"``: MuJoCo's semi-implicit Euler, which is implicit in the joint damping
  (:math:`(M + h D)\,\Delta\dot q = h\,(\tau - c - D\dot q)`): about 4 times cheaper per step
  (8 µs against 34 µs for the Panda), first order, so it departs from the RK4 plants by
  :math:`O(h)`.
- ``"implicit"``, ``"implicitfast"``: implicit in all velocity-dependent forces.

MuJoCo's friction loss and joint limits act through its constraint solver (a Pinocchio plant
has neither); contacts are off unless ``contacts=True``.

**Payloads.** A payload event adds its rigid body to the MuJoCo body of its link (the body of
that name, else the body its frame's joint moves, the payload moved into that body's frame):
at the event's time the body's ``body_mass``, ``body_ipos`` (centre of mass), ``body_iquat``
and ``body_inertia`` (principal axes and moments about the new centre of mass, parallel-axis
sums of the body's and the payload's) are set and ``mj_setConst`` recomputes the model's
derived constants. The result has the inertia of :meth:`Robot.with_payload`. A step takes the
parameters in force at its start time, for the whole step; a Pinocchio plant's RK4 stages at
or after an event already see it, so the two plants differ over the one step that ends at or
straddles an event.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_positive_float
from ..control.friction import FrictionParameterization
from ..control.parameterization import Parameterization
from ..model.payload import Payload, PayloadEvent
from ..model.robot import Robot
from .mujoco_model import build_arm, full_mass_matrix, import_mujoco
from .plant import segment_at, true_parameters_or_none

#: MuJoCo's warnings that it reset a bad state or refused a bad control (a diverged step).
_BAD_STATE = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC", "mjWARN_BADCTRL")


class MujocoPlant:
    """MuJoCo simulating the arm of ``robot``'s file, with payloads attached at given times.

    Args:
        robot: The true arm: its file (``robot.source``, or its URDF/MJCF text), locked joints
            and gravity; its Pinocchio model gives the joint order and the true parameters.
        payloads: Payload events (a payload's ``link`` is a link or frame of ``robot``).
        timestep: MuJoCo's step [s] (:meth:`step` sets it to the ``dt`` it is given).
        integrator: ``"rk4"`` (default), ``"euler"``, ``"implicit"`` or ``"implicitfast"``.
        contacts: Whether MuJoCo computes contacts (default off: the arm's links would touch).
        joint_limits: Whether MuJoCo enforces the joints' ranges (default on, as the file).
        meshes: Whether to load the meshes MuJoCo can read (contacts and pictures need them;
            ``False`` loads faster and gives no notice).

    Raises:
        MissingDependencyError: MuJoCo is not installed (``pip install 'pinadapt[mujoco]'``).
        URDFError: MuJoCo cannot read the file or builds another arm from it than Pinocchio
            (an ``MJCFError`` for an MJCF).
        UnknownLinkError: A payload's link that ``robot`` does not have.
    """

    def __init__(
        self,
        robot: Robot,
        payloads: Sequence[PayloadEvent] = (),
        *,
        timestep: float = 1e-3,
        integrator: str = "rk4",
        contacts: bool = False,
        joint_limits: bool = True,
        meshes: bool = True,
    ) -> None:
        self._mujoco = mujoco = import_mujoco()
        events = sorted(payloads, key=lambda event: event.time)
        self.robot, self.events = robot, tuple(events)
        self.nq, self.nv = robot.nq, robot.nv
        self.integrator = integrator
        arm = build_arm(
            robot,
            timestep=as_positive_float("timestep", timestep),
            integrator=integrator,
            contacts=bool(contacts),
            joint_limits=bool(joint_limits),
            meshes=bool(meshes),
        )
        self.model, self.data = arm.model, mujoco.MjData(arm.model)
        self._qpos, self._dof, self._continuous = arm.qpos, arm.dof, list(arm.continuous)
        self._plain = (
            not arm.continuous
            and np.array_equal(arm.qpos, np.arange(self.nq))
            and np.array_equal(arm.dof, np.arange(self.nv))
        )
        #: The file's torque limits [N·m, N] per joint (``inf``: none), for the controller.
        self.torque_limits: FloatArray = arm.torque_limits
        #: Names of the meshes left out (MuJoCo cannot read them).
        self.dropped_meshes = arm.dropped_meshes
        self._times = [-math.inf, *(event.time for event in events)]
        self._robots = [robot]
        self._inertials = [_inertials(self.model)]
        for event in events:
            self._robots.append(self._robots[-1].with_payload(event.payload))
            self._inertials.append(self._with_payload(self._inertials[-1], event.payload))
        self._active = 0
        self._span = (-math.inf, self._times[1] if events else math.inf)  # of the active one
        self._cache: dict[tuple[int, int], FloatArray | None] = {}
        self._views()

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        payloads: Sequence[PayloadEvent] = (),
        *,
        locked_joints: Iterable[str] | Mapping[str, float | None] = (),
        gravity: ArrayLike | None = None,
        package_dirs: Iterable[str | Path] | None = None,
        **options: Any,
    ) -> MujocoPlant:
        """The plant of a URDF or MJCF file (:meth:`Robot.from_file`; ``options`` as above)."""
        robot = Robot.from_file(
            path, package_dirs=package_dirs, locked_joints=locked_joints, gravity=gravity
        )
        return cls(robot, payloads, **options)

    # ----------------------------------------------------------------- description
    @property
    def event_times(self) -> tuple[float, ...]:
        """Times [s] at which payloads attach."""
        return tuple(self._times[1:])

    @property
    def armature(self) -> FloatArray:
        """MuJoCo's joint armature [kg·m², kg] (robot order)."""
        return np.array(self.model.dof_armature[self._dof])

    @property
    def damping(self) -> FloatArray:
        """MuJoCo's joint damping [N·m·s/rad, N·s/m] (robot order)."""
        return np.array(self.model.dof_damping[self._dof])

    @property
    def friction_loss(self) -> FloatArray:
        """MuJoCo's joint friction loss [N·m, N] (robot order)."""
        return np.array(self.model.dof_frictionloss[self._dof])

    def robot_at(self, t: float) -> Robot:
        """The Pinocchio robot with the payloads attached by ``t`` (for the true parameters)."""
        return self._robots[self._segment(t)]

    def _segment(self, t: float) -> int:
        return segment_at(self._times, t)

    # ----------------------------------------------------------------- state
    def _views(self) -> None:
        """Live views of ``data``'s arrays and warning counters (the hot path reuses them)."""
        data, warnings = self.data, self._mujoco.mjtWarning.__members__
        self._qpos_view, self._qvel_view, self._ctrl = data.qpos, data.qvel, data.ctrl
        self._warnings = [data.warning[int(warnings[name])] for name in _BAD_STATE]
        self._option, self._timestep = self.model.opt, float(self.model.opt.timestep)

    def _bad_states(self) -> int:
        """How many bad states or controls MuJoCo has met in ``data`` so far."""
        qpos, qvel, qacc, ctrl = self._warnings
        return int(qpos.number + qvel.number + qacc.number + ctrl.number)

    def _use(self, t: float) -> None:
        """Put the payload segment in force at ``t`` into the model."""
        start, end = self._span
        if start <= t < end:  # the hot path: still in the active segment
            return
        i = self._segment(t)
        times = [*self._times, math.inf]
        self._span = (times[i], times[i + 1])
        if i == self._active:
            return
        mass, ipos, iquat, inertia = self._inertials[i]
        self.model.body_mass[:], self.model.body_ipos[:] = mass, ipos
        self.model.body_iquat[:], self.model.body_inertia[:] = iquat, inertia
        self._mujoco.mj_setConst(self.model, self.data)
        self._active = i

    def _set(self, q: FloatArray, qdot: FloatArray | None = None, data: Any = None) -> None:
        """Write a configuration (and velocity) of the robot into ``data`` (default ours)."""
        qpos, qvel = (self._qpos_view, self._qvel_view) if data is None else (data.qpos, data.qvel)
        if self._plain:
            qpos[:] = q
            if qdot is not None:
                qvel[:] = qdot
            return
        qpos[self._qpos] = self.angles(q)
        if qdot is not None:
            qvel[self._dof] = qdot

    def _state(self) -> tuple[FloatArray, FloatArray]:
        qpos, qvel = self._qpos_view, self._qvel_view
        if self._plain:
            return qpos.copy(), qvel.copy()
        angles = qpos[self._qpos]
        q = self.robot.configuration(angles) if self._continuous else angles.copy()
        return q, qvel[self._dof].copy()

    def integrate(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """``pin.integrate``: continuous joints stay on the unit circle."""
        return self.robot.integrate(q, dq)

    def angles(self, q: FloatArray) -> FloatArray:
        """Joint coordinates of a configuration (MuJoCo's ``qpos`` of the joints)."""
        return self.robot.angles(q) if self.nq != self.nv else np.array(q, dtype=float)

    # ----------------------------------------------------------------- dynamics
    def step(
        self, t: float, q: FloatArray, qdot: FloatArray, tau: FloatArray, dt: float
    ) -> tuple[FloatArray, FloatArray]:
        """The state one step ``dt`` [s] after ``(q, qdot)`` at ``t`` under ``tau`` (held).

        One ``mj_step`` of the chosen integrator. A state MuJoCo finds bad (and resets) or a
        torque it refuses is returned as NaN, so that the loop reports the divergence
        (MuJoCo itself prints its warning and appends it to ``MUJOCO_LOG.TXT`` in the
        working folder, unless ``mujoco.set_mju_user_warning`` installs another handler).
        """
        if self.events:
            self._use(t)
        if dt != self._timestep:
            self._option.timestep = self._timestep = float(dt)
        self._set(q, qdot)
        self._ctrl[:] = tau
        self.data.time = t
        bad = self._bad_states()
        self._mujoco.mj_step(self.model, self.data)
        if self._bad_states() != bad:
            return np.full(self.nq, np.nan), np.full(self.nv, np.nan)
        return self._state()

    def acceleration(
        self, t: float, q: FloatArray, qdot: FloatArray, tau: FloatArray
    ) -> FloatArray:
        """MuJoCo's :math:`\\ddot q` (``mj_forward``'s ``qacc``).

        Damping, friction loss and active joint limits included.
        """
        self._use(t)
        self._set(q, qdot)
        self._ctrl[:] = tau
        self._mujoco.mj_forward(self.model, self.data)
        return np.array(self.data.qacc[self._dof])

    def bias(self, q: FloatArray, qdot: FloatArray, t: float = 0.0) -> FloatArray:
        """MuJoCo's bias forces :math:`C(q, \\dot q)\\dot q + g(q)` (``qfrc_bias``)."""
        self._use(t)
        self._set(q, qdot)
        self._mujoco.mj_forward(self.model, self.data)
        return np.array(self.data.qfrc_bias[self._dof])

    def mass_matrix(self, t: float, q: FloatArray) -> FloatArray:
        """MuJoCo's :math:`M(q)` at ``t`` (armature included), in the robot's joint order."""
        self._use(t)
        self._set(q, np.zeros(self.nv))
        self._mujoco.mj_forward(self.model, self.data)
        M = full_mass_matrix(self._mujoco, self.model, self.data)
        return np.array(M[np.ix_(self._dof, self._dof)])

    def kinetic_energy(self, t: float, q: FloatArray, v: FloatArray) -> float:
        """:math:`\\tfrac12 v^T M(q) v` with MuJoCo's :math:`M`."""
        return 0.5 * float(v @ self.mass_matrix(t, q) @ v)

    def true_parameters(self, t: float, parameterization: Parameterization) -> FloatArray | None:
        """The true parameters at ``t`` in ``parameterization``'s coordinates (cached).

        From the robot of the same file (with the payloads by then); ``None`` where the
        parameterisation's robot has other bodies. A friction parameterisation's truth is
        MuJoCo's damping (viscous) and friction loss (Coulomb).
        """
        robot = self.robot_at(t)
        key = (id(robot), id(parameterization))
        if key not in self._cache:
            friction = None
            if isinstance(parameterization, FrictionParameterization):
                friction = (self.damping, self.friction_loss)
            self._cache[key] = true_parameters_or_none(parameterization, robot, friction)
        return self._cache[key]

    # ----------------------------------------------------------------- payloads
    def _with_payload(self, inertials: tuple[FloatArray, ...], payload: Payload) -> Any:
        """The body inertials ``inertials`` with ``payload`` added to its link's body."""
        body, rotation, origin = self._payload_body(payload)
        mass, ipos, iquat, inertia = (array.copy() for array in inertials)
        com = rotation @ payload.com + origin
        spread = rotation @ payload.inertia @ rotation.T
        combined = _combine(mass[body], ipos[body], iquat[body], inertia[body],
                            payload.mass, com, spread)  # fmt: skip
        mass[body], ipos[body], iquat[body], inertia[body] = combined
        return mass, ipos, iquat, inertia

    def _payload_body(self, payload: Payload) -> tuple[int, FloatArray, FloatArray]:
        """The MuJoCo body a payload's link is on, and the link frame's pose in that body."""
        mujoco, model = self._mujoco, self.model
        joint, placement = self.robot.frame_placement(payload.link)  # raises, listing links
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, payload.link)
        if body < 0:
            name = str(self.robot.model.names[joint])
            body = int(model.jnt_bodyid[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)])
        pin_data = self.robot.model.createData()
        neutral = self.robot.neutral()
        pin.forwardKinematics(self.robot.model, pin_data, neutral)
        frame = pin_data.oMi[joint] * placement
        data = mujoco.MjData(model)
        self._set(neutral, data=data)
        mujoco.mj_kinematics(model, data)
        world = pin.SE3(data.xmat[body].reshape(3, 3).copy(), data.xpos[body].copy())
        relative = world.inverse() * frame
        return body, np.array(relative.rotation), np.array(relative.translation)


def _inertials(model: Any) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    return (model.body_mass.copy(), model.body_ipos.copy(), model.body_iquat.copy(),
            model.body_inertia.copy())  # fmt: skip


def _combine(
    mass: float,
    com: FloatArray,
    quat: FloatArray,
    moments: FloatArray,
    added_mass: float,
    added_com: FloatArray,
    added_inertia: FloatArray,
) -> tuple[float, FloatArray, FloatArray, FloatArray]:
    """A body (MuJoCo's mass, centre, principal frame and moments) with a rigid body added.

    The inertias about the new centre of mass add by the parallel-axis theorem; the sum is
    diagonalised again into principal moments and a right-handed principal frame.
    """
    total = mass + added_mass
    if total <= 0.0:
        return mass, com, quat, moments
    center = (mass * com + added_mass * added_com) / total
    w, x, y, z = quat
    rotation = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
    inertia = rotation @ np.diag(moments) @ rotation.T + added_inertia
    for m, c in ((mass, com), (added_mass, added_com)):
        d = c - center
        inertia = inertia + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    values, axes = np.linalg.eigh(0.5 * (inertia + inertia.T))
    if np.linalg.det(axes) < 0.0:
        axes[:, 0] = -axes[:, 0]
    q = pin.Quaternion(axes)
    return total, center, np.array([q.w, q.x, q.y, q.z]), np.maximum(values, 0.0)
