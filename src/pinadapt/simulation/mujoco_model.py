r"""MuJoCo's model of a pinadapt robot's file: the arm Pinocchio reads, made a MuJoCo plant.

:func:`build_arm` loads the robot's URDF or MJCF into a ``mujoco.MjSpec`` and makes it the
arm the :class:`~pinadapt.model.robot.Robot` of the same file describes:

- **inertials from** ``<inertial>`` **only**: ``<compiler inertiafromgeom="false">`` (MuJoCo's
  default ``auto`` would take a URDF link's inertia from its geometry where the file gives
  none, and dropped meshes would change it); bodies are not fused (``fusestatic="false"``),
  so every link a payload may name is a body;
- **meshes** MuJoCo cannot read (``.dae``, a ``package://`` path that resolves nowhere, a
  missing file) are dropped with one :class:`MujocoWarning`; they matter for contacts and
  pictures only (``meshes=False`` drops them all, silently: loading is faster). A URDF's
  ``<visual>`` elements are dropped as MuJoCo's URDF importer does;
- **actuators**: the file's actuators (an MJCF's position servos) are replaced by one motor
  per joint, in the robot's joint order, with unit gear and no control or force range: the
  plant applies the torque it is given. The file's limits (an actuator's ``forcerange``, a
  motor's ``ctrlrange`` times its gear, a joint's ``actuatorfrcrange``, a URDF's ``effort``)
  are :attr:`MujocoArm.torque_limits`, for the controller to saturate to;
- **the joints** the robot locked are removed (the body stays at the joint's reference
  position, which must be the locked one); equality constraints, tendons, sensors and
  keyframes are removed too (the arm is an open chain, as Pinocchio reads it);
- the file's joint **armature, damping and friction loss** are kept; its springs too (with a
  :class:`MujocoWarning`: Pinocchio's model has none);
- ``timestep``, ``integrator``, gravity (the robot's), contacts (off unless asked) and joint
  limits are options of the model.

The result is checked against the robot: :math:`M(q)` (armature included) and the bias forces
:math:`C(q, \dot q)\dot q + g(q)` at a random state must agree to :data:`AGREEMENT`, the
armature and damping exactly; otherwise the file is refused saying by how much.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..exceptions import (
    InvalidValueError,
    MissingDependencyError,
    MJCFError,
    PinadaptWarning,
    URDFError,
)
from ..model.robot import Robot
from .mujoco_urdf import READABLE as READABLE_MESHES
from .mujoco_urdf import urdf_for_mujoco

#: Integrators by name (see :class:`~pinadapt.simulation.mujoco_plant.MujocoPlant`).
INTEGRATORS = ("rk4", "euler", "implicit", "implicitfast")
#: Relative agreement of MuJoCo's and Pinocchio's M(q) and bias forces required of a file.
AGREEMENT = 1e-8


class MujocoWarning(PinadaptWarning):
    """Something of the robot's file the MuJoCo plant leaves out or adds (one notice each)."""


@dataclass(frozen=True)
class MujocoArm:
    """A compiled MuJoCo model and where the robot's joints are in it.

    Attributes:
        model: The ``mujoco.MjModel``.
        qpos: Address in ``qpos`` of each of the robot's joints (robot order).
        dof: Address in ``qvel``/``qacc`` of each joint.
        continuous: Indices (robot order) of the robot's continuous joints (a MuJoCo hinge
            angle, a (cos, sin) pair in the robot's configuration).
        torque_limits: The file's torque limit of each joint [N·m, N] (``inf``: none).
        dropped_meshes: Names of the meshes left out.
    """

    model: Any
    qpos: Any
    dof: Any
    continuous: tuple[int, ...]
    torque_limits: FloatArray
    dropped_meshes: tuple[str, ...]


def import_mujoco() -> Any:
    """The ``mujoco`` module.

    Raises:
        MissingDependencyError: It is not installed (the message names the extra).
    """
    try:
        import mujoco
    except ImportError:
        raise MissingDependencyError("mujoco", "mujoco", "the MuJoCo plant") from None
    return mujoco


def build_arm(
    robot: Robot,
    *,
    timestep: float,
    integrator: str,
    contacts: bool,
    joint_limits: bool,
    meshes: bool = True,
) -> MujocoArm:
    """MuJoCo's model of ``robot``'s file (see the module docs).

    Raises:
        MissingDependencyError: MuJoCo is not installed.
        InvalidValueError: An unknown integrator, a joint locked away from its reference.
        URDFError: MuJoCo cannot compile the file, or builds another arm than Pinocchio
            (an :class:`~pinadapt.exceptions.MJCFError` for an MJCF).
    """
    mujoco = import_mujoco()
    if integrator not in INTEGRATORS:
        raise InvalidValueError(
            "integrator", f"must be one of {', '.join(INTEGRATORS)}, got {integrator!r}"
        )
    spec, dropped = _load(mujoco, robot, meshes)
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.fusestatic = False
    dropped += _drop_meshes(spec, _mesh_folder(spec, robot), everything=not meshes)
    limits = _file_limits(mujoco, spec, robot)
    _strip(mujoco, spec, robot)
    for name in robot.joint_names:
        motor = spec.add_actuator(name=f"pinadapt_motor_{name}", target=name)
        motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
        motor.set_to_motor()  # unit gain, no bias, unit gear
        motor.ctrllimited = motor.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
    _options(mujoco, spec, robot, timestep, integrator, contacts, joint_limits)
    try:
        model = spec.compile()
    except ValueError as error:
        raise _file_error(robot, f"MuJoCo cannot compile it ({error})") from None
    arm = _locate(mujoco, model, robot, limits, tuple(dropped))
    if dropped:
        more = f" and {len(dropped) - 4} more" if len(dropped) > 4 else ""
        shown = ", ".join(dropped[:4]) + more
        warnings.warn(
            f"{len(dropped)} mesh(es) MuJoCo cannot read were left out of the plant ({shown});"
            " they matter for contacts and pictures only",
            MujocoWarning,
            stacklevel=3,
        )
    if np.any(model.jnt_stiffness):
        warnings.warn(
            "the file's joint springs (stiffness) act in the MuJoCo plant only: Pinocchio's"
            " model of it has none",
            MujocoWarning,
            stacklevel=3,
        )
    check_agreement(mujoco, arm, robot)
    return arm


def _file_error(robot: Robot, reason: str) -> URDFError:
    reason = "; ".join(line.strip() for line in reason.splitlines() if line.strip())
    if "mass and inertia of moving bodies" in reason:
        reason += " (the MuJoCo plant takes inertials from <inertial> only, never from geometry)"
    if robot.mjcf is not None:
        return MJCFError(robot.source, reason)
    return URDFError(robot.source, reason)


def _load(mujoco: Any, robot: Robot, meshes: bool) -> tuple[Any, list[str]]:
    """The spec of the robot's file, and the URDF meshes left out on the way."""
    try:
        if robot.mjcf is not None:
            if robot.source is not None and robot.source.is_file():
                return mujoco.MjSpec.from_file(str(robot.source)), []
            return mujoco.MjSpec.from_string(robot.mjcf), []
        if robot.urdf is None:
            raise InvalidValueError(
                "robot", "has no URDF or MJCF text: MuJoCo needs the file the arm came from"
            )
        text, dropped = urdf_for_mujoco(robot.urdf, robot.package_dirs, robot.source, meshes=meshes)
        return mujoco.MjSpec.from_string(text), dropped
    except ValueError as error:
        if isinstance(error, InvalidValueError):
            raise
        raise _file_error(robot, f"MuJoCo cannot read it ({error})") from None


def _mesh_folder(spec: Any, robot: Robot) -> Path:
    base = robot.source.resolve().parent if robot.source is not None else Path.cwd()
    folder = Path(spec.meshdir or spec.compiler.meshdir or "")
    return folder if folder.is_absolute() else base / folder


def _drop_meshes(spec: Any, folder: Path, *, everything: bool) -> list[str]:
    """Delete the meshes MuJoCo cannot read (or all), and their geoms; the first are listed."""
    dropped = []
    for mesh in list(spec.meshes):
        path = Path(mesh.file) if Path(mesh.file).is_absolute() else folder / mesh.file
        readable = not mesh.file or (path.suffix.lower() in READABLE_MESHES and path.is_file())
        if readable and not everything:  # a file it reads, or a mesh given by its vertices
            continue
        for geom in list(spec.geoms):
            if geom.meshname == mesh.name:
                spec.delete(geom)
        if not readable:
            dropped.append(mesh.name or mesh.file)
        spec.delete(mesh)
    return dropped


def _limited(mujoco: Any, flag: Any, bounds: Any) -> bool:
    """MuJoCo's ``limited``: true, or ``auto`` with a range given (``autolimits``)."""
    if flag == mujoco.mjtLimited.mjLIMITED_TRUE:
        return True
    return bool(flag == mujoco.mjtLimited.mjLIMITED_AUTO and np.any(np.asarray(bounds) != 0.0))


def _file_limits(mujoco: Any, spec: Any, robot: Robot) -> FloatArray:
    """The torque limit of each of the robot's joints the file gives (``inf``: none)."""
    from ..control.actuators import effort_limits

    limits = effort_limits(robot) if robot.mjcf is None else np.full(robot.nv, np.inf)
    index = {name: i for i, name in enumerate(robot.joint_names)}
    for joint in spec.joints:
        if joint.name in index and _limited(mujoco, joint.actfrclimited, joint.actfrcrange):
            i = index[joint.name]
            limits[i] = min(limits[i], float(np.min(np.abs(joint.actfrcrange))))
    for actuator in spec.actuators:
        k = index.get(actuator.target)
        if k is None or actuator.trntype != mujoco.mjtTrn.mjTRN_JOINT:
            continue
        if _limited(mujoco, actuator.forcelimited, actuator.forcerange):
            limits[k] = min(limits[k], float(np.min(np.abs(actuator.forcerange))))
        elif actuator.biastype == mujoco.mjtBias.mjBIAS_NONE and _limited(
            mujoco, actuator.ctrllimited, actuator.ctrlrange
        ):  # a motor: its force is gear times its control
            gear = abs(float(actuator.gear[0]))
            limits[k] = min(limits[k], gear * float(np.min(np.abs(actuator.ctrlrange))))
    limits[~(limits > 0.0)] = np.inf
    return limits


def _strip(mujoco: Any, spec: Any, robot: Robot) -> None:
    """Remove actuators, sensors, constraints, tendons, keyframes and the locked joints."""
    if any(np.any(a.armature) or np.any(a.damping) for a in spec.actuators):
        warnings.warn(
            "the file's actuators have armature or damping: they are replaced by motors"
            " without (Pinocchio does not read them either)",
            MujocoWarning,
            stacklevel=4,
        )
    for group in ("actuators", "sensors", "equalities", "tendons", "keys"):
        for element in list(getattr(spec, group)):
            spec.delete(element)
    scale = np.pi / 180.0 if spec.compiler.degree else 1.0
    for joint in list(spec.joints):
        if joint.name not in robot.locked_joints:
            continue
        position = robot.locked_joints[joint.name] or 0.0
        hinge = joint.type == mujoco.mjtJoint.mjJNT_HINGE
        reference = float(joint.ref) * (scale if hinge else 1.0)
        if abs(float(position) - reference) > 1e-12:
            raise InvalidValueError(
                "locked joints",
                f"the MuJoCo plant locks '{joint.name}' at its reference position "
                f"{reference:g} only, not at {float(position):g}",
            )
        spec.delete(joint)


def _options(
    mujoco: Any,
    spec: Any,
    robot: Robot,
    timestep: float,
    integrator: str,
    contacts: bool,
    joint_limits: bool,
) -> None:
    option = spec.option
    option.timestep = float(timestep)
    option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    option.gravity = robot.gravity
    for flag, keep in ((mujoco.mjtDisableBit.mjDSBL_CONTACT, contacts),
                       (mujoco.mjtDisableBit.mjDSBL_LIMIT, joint_limits)):  # fmt: skip
        option.disableflags = (option.disableflags & ~int(flag)) | (0 if keep else int(flag))
    for joint in spec.joints:  # the plant applies the torque it is given (limits: above)
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE


def _locate(
    mujoco: Any, model: Any, robot: Robot, limits: FloatArray, dropped: tuple[str, ...]
) -> MujocoArm:
    """Where each of the robot's joints is in the compiled model (matched by name)."""
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)]
    kinds = {int(mujoco.mjtJoint.mjJNT_HINGE): "hinge", int(mujoco.mjtJoint.mjJNT_SLIDE): "slide"}
    qpos, dof = [], []
    for joint in robot.joints:
        if joint.name not in names:
            known = ", ".join(names)
            raise _file_error(robot, f"MuJoCo has no joint '{joint.name}' (it has {known})")
        j = names.index(joint.name)
        kind = kinds.get(int(model.jnt_type[j]), "free or ball")
        if kind != ("slide" if joint.kind == "prismatic" else "hinge"):
            raise _file_error(
                robot, f"MuJoCo's joint '{joint.name}' is a {kind} joint, Pinocchio's {joint.kind}"
            )
        qpos.append(int(model.jnt_qposadr[j]))
        dof.append(int(model.jnt_dofadr[j]))
    if model.nv != robot.nv:
        extra = sorted(set(names) - set(robot.joint_names))
        raise _file_error(robot, f"MuJoCo has joints the robot has not: {', '.join(extra)}")
    continuous = tuple(i for i, j in enumerate(robot.joints) if j.kind == "continuous")
    return MujocoArm(
        model, np.array(qpos, dtype=np.intp), np.array(dof, dtype=np.intp), continuous,
        limits, dropped,
    )  # fmt: skip


def full_mass_matrix(mujoco: Any, model: Any, data: Any) -> FloatArray:
    """MuJoCo's dense :math:`M` of ``data`` (after ``mj_forward``), in MuJoCo's order."""
    M = np.zeros((model.nv, model.nv))
    try:
        mujoco.mj_fullM(model, data, M)  # MuJoCo 4
    except TypeError:  # pragma: no cover - MuJoCo 3: mj_fullM(m, dst, qM)
        mujoco.mj_fullM(model, M, data.qM)
    return M


def check_agreement(mujoco: Any, arm: MujocoArm, robot: Robot) -> None:
    """Refuse a file MuJoCo and Pinocchio read as different arms (see the module docs)."""
    model, data = arm.model, mujoco.MjData(arm.model)
    rng = np.random.default_rng(0)
    angles, qdot = rng.uniform(-1.0, 1.0, robot.nv), rng.uniform(-1.0, 1.0, robot.nv)
    data.qpos[arm.qpos], data.qvel[arm.dof] = angles, qdot
    mujoco.mj_forward(model, data)
    order = np.ix_(arm.dof, arm.dof)
    q = robot.configuration(angles)
    M = robot.mass_matrix(q)
    bias = np.array(pin.nonLinearEffects(robot.model, robot.model.createData(), q, qdot))
    errors = {
        "M(q)": float(np.max(np.abs(full_mass_matrix(mujoco, model, data)[order] - M))),
        "bias forces": float(np.max(np.abs(data.qfrc_bias[arm.dof] - bias))),
        "armature": float(np.max(np.abs(model.dof_armature[arm.dof] - robot.armature))),
        "damping": float(np.max(np.abs(model.dof_damping[arm.dof] - robot.damping))),
    }
    scale = 1.0 + float(np.max(np.abs(M))) + float(np.max(np.abs(bias)))
    bad = {k: v for k, v in errors.items() if not v <= AGREEMENT * scale}
    if bad:
        implicit = [
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b)
            for b in range(1, model.nbody)
            if model.body_mass[b] == 0.0 and model.body_dofnum[b] > 0
        ]
        hint = f"; massless moving bodies in MuJoCo: {', '.join(implicit)}" if implicit else ""
        differences = ", ".join(f"{k} by {v:.3g}" for k, v in bad.items())
        raise _file_error(
            robot,
            f"MuJoCo and Pinocchio read different arms from it ({differences}){hint}: the "
            "MuJoCo plant takes inertials from <inertial> only, never from geometry",
        )
